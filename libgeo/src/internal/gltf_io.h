/* The glTF reader and writer behind geo_mesh_read / geo_mesh_write for .gltf
 * and .glb (gltf_read.c, gltf_write.c; gltf_missing.c when built without
 * GEO_WITH_GLTF). The reader flattens the file's default scene into `mesh`. */
#ifndef GEO_INTERNAL_GLTF_IO_H
#define GEO_INTERNAL_GLTF_IO_H

#include <stdbool.h>
#include <stdio.h>

#include "geo/io.h"

geo_status geo_gltf_read_stream(FILE *in, const char *name, const geo_read_options *options, geo_mesh *mesh,
                                geo_read_stats *stats);

/* Writes `mesh` as a .glb (glb) or .gltf to `out`; `path` is the target's
 * final path (a .gltf's .bin goes beside it), NULL for stdout. */
geo_status geo_gltf_write_stream(FILE *out, const char *path, const geo_mesh *mesh, const geo_write_options *options,
                                 bool glb);

#endif
