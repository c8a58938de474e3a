/* The glTF reader behind geo_mesh_read for .gltf and .glb (gltf_read.c, or
 * gltf_missing.c when built without GEO_WITH_GLTF): the scene the file's
 * default scene instances, flattened into `mesh`. */
#ifndef GEO_INTERNAL_GLTF_IO_H
#define GEO_INTERNAL_GLTF_IO_H

#include <stdio.h>

#include "geo/io.h"

geo_status geo_gltf_read_stream(FILE *in, const char *name, const geo_read_options *options, geo_mesh *mesh,
                                geo_read_stats *stats);

#endif
