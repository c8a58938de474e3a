/* The pieces of the glTF 2.0 reader, shared by its files (gltf_*.c): the
 * read context, JSON access that names the JSON path of what is wrong
 * (gltf_json.c), the GLB container, data URIs and buffers (gltf_buffers.c),
 * accessors (gltf_accessor.c), materials and images (gltf_material.c) and
 * primitives (gltf_mesh.c). Only built with jansson (GEO_WITH_GLTF).
 *
 * Every size a file declares is checked against the bytes it has before
 * anything is allocated for it; messages read "file: json.path: what". */
#ifndef GEO_INTERNAL_GLTF_H
#define GEO_INTERNAL_GLTF_H

#include <jansson.h>
#include <stdbool.h>
#include <stdint.h>

#include "geo/io.h"
#include "geo/scene.h"

/* glTF's componentType values. */
enum {
    GEO_GLTF_BYTE = 5120,
    GEO_GLTF_UNSIGNED_BYTE = 5121,
    GEO_GLTF_SHORT = 5122,
    GEO_GLTF_UNSIGNED_SHORT = 5123,
    GEO_GLTF_UNSIGNED_INT = 5125,
    GEO_GLTF_FLOAT = 5126
};

/* A byte range the file's data provides (a buffer or buffer view). */
typedef struct geo_gltf_bytes {
    const unsigned char *data;
    uint64_t size;
} geo_gltf_bytes;

typedef struct geo_gltf_view {
    geo_gltf_bytes bytes;
    uint32_t stride;      /* byteStride, 0 when not given */
    unsigned char *owned; /* decompressed (EXT_meshopt_compression), freed with owned_size */
    size_t owned_size;
} geo_gltf_view;

typedef struct geo_gltf_buffer {
    geo_gltf_bytes bytes;
    unsigned char *owned; /* decoded data URI or external file, freed with owned_size */
    size_t owned_size;
    bool fallback;        /* EXT_meshopt_compression's placeholder: no data */
} geo_gltf_buffer;

typedef struct geo_gltf_ctx {
    const char *name;     /* the file, for messages */
    const char *base_dir; /* directory external URIs are relative to, or NULL */
    const geo_allocator *allocator;
    uint64_t memory_limit;
    geo_read_stats *stats;
    json_t *root;
    geo_gltf_bytes glb_bin; /* the GLB's BIN chunk (data NULL when none) */
    bool is_glb;
    geo_gltf_buffer *buffers;
    uint32_t buffer_count;
    geo_gltf_view *views;
    uint32_t view_count;
    uint32_t accessor_count;
} geo_gltf_ctx;

/* ---- messages and JSON (gltf_json.c) ------------------------------------ */

/* Fails with "name: path: message" (path may be ""). */
geo_status geo_gltf_fail(const geo_gltf_ctx *c, geo_status status, const char *path, const char *format, ...)
    GEO_PRINTF(4, 5);
/* Parses the JSON text; a syntax error names its line and column. */
geo_status geo_gltf_parse_json(geo_gltf_ctx *c, const char *text, size_t size);

/* Members of `obj` (at JSON path `path`). Absent optional members leave the
 * default; present ones of the wrong type fail naming path.key. */
geo_status geo_gltf_get_object(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path,
                               json_t **out); /* NULL when absent */
geo_status geo_gltf_get_array(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path,
                              json_t **out); /* NULL when absent */
geo_status geo_gltf_get_string(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path,
                               const char **out); /* NULL when absent */
geo_status geo_gltf_get_uint(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path, bool required,
                             uint64_t max, uint64_t *out);
/* An index into an array of `count` elements named `what`; GEO_SCENE_NONE when absent. */
geo_status geo_gltf_get_index(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path,
                              uint32_t count, const char *what, int32_t *out);
geo_status geo_gltf_get_number(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path,
                               float *out); /* finite, within float range */
geo_status geo_gltf_get_bool(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path, bool *out);
/* An array of exactly n numbers. */
geo_status geo_gltf_get_floats(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path, float *out,
                               size_t n);
/* The top-level array `key` of objects (NULL when absent) and its length. */
geo_status geo_gltf_top_array(const geo_gltf_ctx *c, const char *key, json_t **out, uint32_t *count);
/* A copy of a string through the context's allocator (NULL stays NULL). */
/* A zeroed array of `count` items (NULL for none), refused past the memory
 * limit before anything is allocated; `what` names the items ("nodes"). */
geo_status geo_gltf_alloc_array(const geo_gltf_ctx *c, uint32_t count, size_t size, const char *what, void **out);
geo_status geo_gltf_strdup(const geo_gltf_ctx *c, const char *s, char **out);

/* ---- container, URIs, buffers (gltf_buffers.c) -------------------------- */

/* Splits a GLB into its JSON text and BIN chunk (c->glb_bin). */
geo_status geo_gltf_parse_glb(geo_gltf_ctx *c, const unsigned char *data, size_t size, const char **json,
                              size_t *json_size);
/* Decodes the base64 payload of a data URI ("data:...;base64,...") into a
 * new block; GEO_ERR_INVALID_DATA naming `path` for bad characters. */
geo_status geo_gltf_decode_data_uri(const geo_gltf_ctx *c, const char *uri, const char *path, unsigned char **out,
                                    size_t *size);
/* Reads an external file named by a relative URI (percent-decoded, resolved
 * against c->base_dir); GEO_ERR_IO naming the file when it cannot be read. */
geo_status geo_gltf_read_uri_file(const geo_gltf_ctx *c, const char *uri, const char *path, unsigned char **out,
                                  size_t *size);
/* Loads buffers and buffer views into c. */
geo_status geo_gltf_load_buffers(geo_gltf_ctx *c);
void geo_gltf_free_buffers(geo_gltf_ctx *c);

/* EXT_meshopt_compression (gltf_meshopt.c, with libmeshoptimizer's
 * decoders and filters): whether the build has them, whether a buffer is
 * the extension's data-less fallback, and a view's bytes decoded from the
 * extension object `ext` into v->owned. */
bool geo_gltf_meshopt_supported(void);
bool geo_gltf_is_meshopt_fallback(json_t *buffer);
geo_status geo_gltf_decode_meshopt_view(geo_gltf_ctx *c, json_t *ext, const char *path, uint64_t byte_length,
                                        geo_gltf_view *v);

/* ---- accessors (gltf_accessor.c) ---------------------------------------- */

/* A decoded description of an accessor: where its elements are and what
 * they are, sparse substitution included. */
typedef struct geo_gltf_accessor {
    uint32_t component_type;
    uint32_t components; /* 1 (SCALAR) .. 4 (VEC4); 4, 9, 16 for MAT2..4 */
    bool normalized;
    uint64_t count;
    geo_gltf_bytes data; /* from the accessor's byteOffset to its view's end; data NULL: zeros */
    uint32_t stride;     /* the view's byteStride, 0: packed */
    uint64_t sparse_count;
    uint32_t sparse_index_type;
    geo_gltf_bytes sparse_indices, sparse_values; /* from their byteOffsets */
} geo_gltf_accessor;

/* Bytes of one component of a componentType, 0 for an unknown type. */
uint32_t geo_gltf_component_size(uint32_t component_type);
/* Checks that every element (and sparse entry) lies within its bytes, with
 * overflow-checked arithmetic, and that the types are valid; `path` names
 * the accessor in messages. */
geo_status geo_gltf_accessor_check(const geo_gltf_ctx *c, const geo_gltf_accessor *a, const char *path);
/* count * components floats (normalized integers mapped as glTF §3.11
 * says; others converted), sparse values substituted. Checks first. */
geo_status geo_gltf_accessor_floats(const geo_gltf_ctx *c, const geo_gltf_accessor *a, const char *path,
                                    float *out);
/* count unsigned integers of a SCALAR accessor of unsigned component type. */
geo_status geo_gltf_accessor_uints(const geo_gltf_ctx *c, const geo_gltf_accessor *a, const char *path,
                                   uint32_t *out);
/* accessors[index] of the file as a geo_gltf_accessor. */
geo_status geo_gltf_accessor_get(const geo_gltf_ctx *c, uint32_t index, geo_gltf_accessor *out);

/* ---- scene parts (gltf_material.c, gltf_mesh.c) ------------------------- */

geo_status geo_gltf_read_images(geo_gltf_ctx *c, geo_scene *scene);
geo_status geo_gltf_read_samplers(geo_gltf_ctx *c, geo_scene *scene);
geo_status geo_gltf_read_textures(geo_gltf_ctx *c, geo_scene *scene);
geo_status geo_gltf_read_materials(geo_gltf_ctx *c, geo_scene *scene);
geo_status geo_gltf_read_meshes(geo_gltf_ctx *c, geo_scene *scene);
/* A KHR_draco_mesh_compression primitive (the extension object `draco`)
 * decoded into an empty mesh (gltf_draco.c). */
geo_status geo_gltf_read_draco_primitive(geo_gltf_ctx *c, json_t *draco, const char *path, uint64_t vertex_count,
                                         geo_mesh *mesh);

#endif
