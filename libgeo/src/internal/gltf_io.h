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
 * (gltf_write_mesh.c), compressed as `gltf` says (NULL: not); `path` is the
 * target's final path (a .gltf's .bin goes beside it), NULL for stdout. */
struct geo_gltf_write_options;
geo_status geo_gltf_write_mesh_stream(FILE *out, const char *path, const geo_mesh *mesh,
                                      const geo_write_options *options, const struct geo_gltf_write_options *gltf,
                                      bool glb);
/* geo_mesh_write in `format`, resolved, with a glTF's compression (`gltf`,
 * checked first; NULL: none) (io.c): checks, texture placement beside the
 * output and the atomic write, for geo_mesh_write and geo_mesh_write_gltf. */
geo_status geo_mesh_write_format(const char *path, const geo_mesh *mesh, const geo_write_options *options,
                                 geo_format format, const struct geo_gltf_write_options *gltf);

/* What geo_scene does not model, kept verbatim (scene_extras.c): JSON
 * whose accessor indices are those of `accessors` (written first, so they
 * keep their numbers), and the accessors' bytes, packed (a vertex
 * attribute's elements padded to 4 bytes: `stride`, 0 when packed). */
struct json_t;
typedef struct geo_extras_accessor {
    struct json_t *json; /* componentType, count, type, normalized, min, max, name */
    unsigned char *data;
    size_t size;
    uint32_t stride;
    bool vertex; /* a vertex attribute (ARRAY_BUFFER) */
} geo_extras_accessor;

struct geo_scene_extras {
    const geo_allocator *allocator;
    uint32_t node_count, mesh_count; /* of the file read */
    struct json_t *animations, *skins; /* arrays, or NULL */
    struct json_t *nodes;  /* per node: {skin, weights} (each optional) */
    struct json_t *meshes; /* per mesh: {weights?, primitives: [{attributes: {JOINTS_n..}, targets?, vertices}]},
                            * vertices -1 for a primitive with nothing kept */
    geo_extras_accessor *accessors;
    uint32_t accessor_count, accessor_capacity;
    bool any;
    char description[512];
};
/* The kept part of mesh `mesh`'s primitive `primitive`, or NULL. */
struct json_t *geo_scene_extras_primitive(const struct geo_scene_extras *x, uint32_t mesh, uint32_t primitive);

/* Writes `scene` the same way (gltf_write.c), with `extras` (may be NULL;
 * the caller has checked geo_scene_extras_fit). Images are written as the
 * scene has them: bytes as buffer views (data URIs on a .gltf's stdout),
 * files by their URI. */
struct geo_scene;
geo_status geo_gltf_write_scene_stream(FILE *out, const char *path, const struct geo_scene *scene,
                                       const struct geo_scene_extras *extras, const geo_write_options *options,
                                       const struct geo_gltf_write_options *gltf, bool glb);

/* "image/png" or "image/jpeg" from the bytes' signature, NULL for neither
 * (the two image types of core glTF). */
const char *geo_gltf_image_mime(const unsigned char *data, size_t size);

/* A whole image file into a new block of `a` (GEO_ERR_IO naming it). */
geo_status geo_gltf_read_image_file(const geo_allocator *a, const char *file, unsigned char **data, size_t *size);

/* EXT_meshopt_compression's modes (gltf_encode_meshopt.c). */
typedef enum geo_gltf_meshopt_mode {
    GEO_GLTF_MESHOPT_ATTRIBUTES,
    GEO_GLTF_MESHOPT_TRIANGLES,
    GEO_GLTF_MESHOPT_INDICES
} geo_gltf_meshopt_mode;
/* `count` elements of `stride` bytes (indices: uint32) coded into a new
 * block of `a` of `capacity` bytes, `size` of them used. */
geo_status geo_gltf_meshopt_encode(const geo_allocator *a, geo_gltf_meshopt_mode mode, const void *data, size_t count,
                                   size_t stride, unsigned char **out, size_t *size, size_t *capacity);
/* Unit normals through meshopt's octahedral filter into `out` (4 bytes an
 * element, `bits` 2..8), the data of a view whose filter is OCTAHEDRAL. */
geo_status geo_gltf_meshopt_filter_oct(const geo_allocator *a, unsigned char *out, uint32_t count, const float *normals,
                                       int bits);

#endif
