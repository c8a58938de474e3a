/* The glTF reader and writer behind geo_mesh_read / geo_mesh_write and
 * geo_scene_write for .gltf and .glb (gltf_read.c, gltf_write.c,
 * gltf_write_mesh.c; gltf_missing.c when built without GEO_WITH_GLTF). The reader flattens the file's default scene into `mesh`. */
#ifndef GEO_INTERNAL_GLTF_IO_H
#define GEO_INTERNAL_GLTF_IO_H

#include <stdbool.h>
#include <stdio.h>

#include "geo/io.h"

geo_status geo_gltf_read_stream(FILE *in, const char *name, const geo_read_options *options, geo_mesh *mesh,
                                geo_read_stats *stats);

/* Writes `mesh` as a .glb (glb) or .gltf to `out`, as a one-node scene
 * (gltf_write_mesh.c); `path` is the target's final path (a .gltf's .bin
 * goes beside it), NULL for stdout. */
geo_status geo_gltf_write_stream(FILE *out, const char *path, const geo_mesh *mesh, const geo_write_options *options,
                                 bool glb);

/* Writes `scene` the same way (gltf_write.c). Images are written as the
 * scene has them: bytes as buffer views (data URIs on a .gltf's stdout),
 * files by their URI. */
struct geo_scene;
geo_status geo_gltf_write_scene_stream(FILE *out, const char *path, const struct geo_scene *scene,
                                       const geo_write_options *options, bool glb);

/* "image/png" or "image/jpeg" from the bytes' signature, NULL for neither
 * (the two image types of core glTF). */
const char *geo_gltf_image_mime(const unsigned char *data, size_t size);

/* A whole image file into a new block of `a` (GEO_ERR_IO naming it). */
geo_status geo_gltf_read_image_file(const geo_allocator *a, const char *file, unsigned char **data, size_t *size);

#endif
