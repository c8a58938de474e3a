/* What the mesh's storage shares with the readers that fill it: a
 * material's strings are freed in one place, so a field added to
 * geo_material is released everywhere. */
#ifndef GEO_INTERNAL_MESH_STORAGE_H
#define GEO_INTERNAL_MESH_STORAGE_H

#include "geo/mesh.h"

/* Frees the name and map strings of *mat (not mat itself). */
void geo_material_free_strings(const geo_allocator *a, geo_material *mat);

#endif
