/* geo_scene: a glTF 2.0 style scene: a node hierarchy over meshes whose
 * primitives are geo_meshes with a material and a mode, metallic-roughness
 * materials, textures, samplers and images.
 *
 * Contract
 * - geo_scene_create / geo_scene_read give a scene freed by geo_scene_destroy;
 *   every array and string in it is owned by the scene and allocated through
 *   its allocator (the JSON parser of the glTF reader keeps its own scratch).
 * - Arrays are plain: `x_count` elements of `x`; cross references are indices
 *   into the scene's arrays, GEO_SCENE_NONE (-1) when absent. The reader checks
 *   every reference, so a read scene holds only valid ones; node graphs are
 *   forests (no node has two parents, no cycle).
 * - Images keep their bytes verbatim (never decoded or re-encoded): `data` for
 *   a buffer view or a data URI, `uri` (as written, not resolved) for a file.
 * - Animations, skins, morph targets and cameras are not held; the first
 *   three can be carried verbatim beside a scene (geo_scene_extras).
 *
 * Entry points
 *   geo_scene_create, geo_scene_destroy
 *   geo_scene_read, geo_scene_read_memory   .gltf / .glb (GEO_WITH_GLTF)
 *   geo_scene_write                         .gltf (+ .bin, images) / .glb (GEO_WITH_GLTF)
 *   geo_scene_extras_read, _read_memory, _destroy, _description, _drop_geometry, _fit,
 *   geo_scene_write_extras
 *                                           animations, skins, morph targets kept verbatim
 *   geo_scene_node_matrix                   a node's local matrix
 *   geo_scene_flatten                       one geo_mesh, world transforms applied
 *   geo_primitive_mode_name, geo_alpha_mode_name
 */
#ifndef GEO_SCENE_H
#define GEO_SCENE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/io.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

#define GEO_SCENE_NONE (-1)

/* glTF's primitive modes, with glTF's values. */
typedef enum geo_primitive_mode {
    GEO_PRIMITIVE_POINTS = 0,
    GEO_PRIMITIVE_LINES = 1,
    GEO_PRIMITIVE_LINE_LOOP = 2,
    GEO_PRIMITIVE_LINE_STRIP = 3,
    GEO_PRIMITIVE_TRIANGLES = 4,
    GEO_PRIMITIVE_TRIANGLE_STRIP = 5,
    GEO_PRIMITIVE_TRIANGLE_FAN = 6
} geo_primitive_mode;
/* "points", "lines", "line_loop", "line_strip", "triangles", "triangle_strip", "triangle_fan". */
const char *geo_primitive_mode_name(geo_primitive_mode mode);

typedef enum geo_alpha_mode { GEO_ALPHA_OPAQUE = 0, GEO_ALPHA_MASK, GEO_ALPHA_BLEND } geo_alpha_mode;
/* "OPAQUE", "MASK", "BLEND" as glTF spells them. */
const char *geo_alpha_mode_name(geo_alpha_mode mode);

/* A material's use of a texture. `scale` is the normal texture's scale or the
 * occlusion texture's strength (1 otherwise). KHR_texture_transform, when
 * present, is kept as read (applied by no one yet). */
typedef struct geo_texture_ref {
    int32_t texture;   /* index into textures, or GEO_SCENE_NONE */
    uint32_t texcoord; /* TEXCOORD_n set */
    float scale;
    bool has_transform;
    float offset[2], rotation, uv_scale[2];
} geo_texture_ref;

typedef struct geo_scene_material {
    char *name;                  /* NULL when unnamed */
    float base_color[4];         /* linear RGBA factor */
    geo_texture_ref base_color_texture;
    float metallic, roughness;
    geo_texture_ref metallic_roughness_texture;
    geo_texture_ref normal_texture;    /* scale */
    geo_texture_ref occlusion_texture; /* strength in scale */
    float emissive[3];
    geo_texture_ref emissive_texture;
    geo_alpha_mode alpha_mode;
    float alpha_cutoff;
    bool double_sided;
    bool unlit; /* KHR_materials_unlit */
} geo_scene_material;

typedef struct geo_scene_sampler {
    char *name;
    int32_t mag_filter, min_filter; /* GL enums, GEO_SCENE_NONE when unset */
    int32_t wrap_s, wrap_t;         /* GL enums (10497 REPEAT by default) */
} geo_scene_sampler;

typedef struct geo_scene_texture {
    char *name;
    int32_t image;   /* GEO_SCENE_NONE when the texture has no source */
    int32_t sampler; /* GEO_SCENE_NONE: the default sampler */
} geo_scene_texture;

typedef struct geo_scene_image {
    char *name;
    char *uri;       /* external file as written in the file (relative to it), else NULL */
    char *mime_type; /* NULL when not given */
    unsigned char *data; /* bytes of a buffer view or data URI, verbatim; NULL for a file */
    size_t size;
    int32_t buffer_view; /* the buffer view the bytes came from, or GEO_SCENE_NONE */
} geo_scene_image;

typedef struct geo_scene_primitive {
    geo_mesh *mesh;     /* triangles for the triangle modes, lines or points otherwise */
    int32_t material;   /* GEO_SCENE_NONE: the default material */
    geo_primitive_mode mode; /* the mode in the file (strips and fans are stored as triangles) */
    /* An earlier primitive of the same mesh with the same vertices (the
     * same attribute accessors, as writers that split a mesh by material
     * make them), or GEO_SCENE_NONE; flattening then shares its vertices
     * instead of repeating them (after checking they hold the same bits). */
    int32_t vertex_source;
} geo_scene_primitive;

typedef struct geo_scene_mesh {
    char *name;
    uint32_t primitive_count;
    geo_scene_primitive *primitives;
} geo_scene_mesh;

typedef struct geo_scene_node {
    char *name;
    int32_t mesh; /* GEO_SCENE_NONE when the node has none */
    uint32_t child_count;
    uint32_t *children;
    bool has_matrix; /* true: `matrix` (column-major); false: translation, rotation, scale */
    float matrix[16];
    float translation[3];
    float rotation[4]; /* unit quaternion x, y, z, w */
    float scale[3];
} geo_scene_node;

typedef struct geo_scene_root {
    char *name;
    uint32_t node_count;
    uint32_t *nodes; /* root nodes */
} geo_scene_root;

typedef struct geo_scene {
    uint32_t node_count, mesh_count, material_count, texture_count, sampler_count, image_count, scene_count;
    geo_scene_node *nodes;
    geo_scene_mesh *meshes;
    geo_scene_material *materials;
    geo_scene_texture *textures;
    geo_scene_sampler *samplers;
    geo_scene_image *images;
    geo_scene_root *scenes;
    int32_t default_scene; /* glTF `scene`, GEO_SCENE_NONE when not given */
    uint32_t extensions_used_count, extensions_required_count;
    char **extensions_used;
    char **extensions_required;
    char *generator; /* asset.generator, or NULL */
    const geo_allocator *allocator;
} geo_scene;

/* An empty scene; `allocator` may be NULL. */
geo_status geo_scene_create(const geo_allocator *allocator, geo_scene **out);
void geo_scene_destroy(geo_scene *scene);
/* The material defaults of glTF (white, metallic 1, roughness 1, opaque, cutoff 0.5). */
void geo_scene_material_init(geo_scene_material *material);
/* The identity transform, no mesh, no children. */
void geo_scene_node_init(geo_scene_node *node);

/* Reads a .gltf (with its .bin and data URIs) or .glb; the format comes from
 * options->format or the extension. Warnings (skipped content) go to stats.
 * Errors name the file and the JSON path ("x.gltf: meshes[0].primitives[0].
 * indices: index 4097 out of range (24 vertices)"); a missing external buffer
 * is GEO_ERR_IO naming it, an unknown extensionsRequired entry
 * GEO_ERR_UNSUPPORTED naming it; GEO_ERR_UNSUPPORTED too when built without
 * GEO_WITH_GLTF. */
geo_status geo_scene_read(const char *path, const geo_read_options *options, geo_scene **out,
                          geo_read_stats *stats);
/* From memory; `name` is used in messages and its directory resolves
 * external buffers (NULL: none can be resolved). */
geo_status geo_scene_read_memory(const void *data, size_t size, const char *name, const geo_read_options *options,
                                 geo_scene **out, geo_read_stats *stats);

/* Writes a scene as a .gltf (with `<stem>.bin` and its images as files
 * beside it) or a .glb (images embedded); the format comes from
 * options->format or the extension (any other is GEO_ERR_UNSUPPORTED).
 * Kept: nodes (names, matrix or TRS, children), every scene and the default
 * one, meshes (names; each primitive with its material and mode: faces as
 * TRIANGLES, polylines as the LINE_STRIP / LINE_LOOP read or as LINES,
 * points as POINTS), materials (every field of geo_scene_material;
 * KHR_materials_unlit and KHR_texture_transform where used), textures,
 * samplers and images. Primitives of a mesh whose vertex_source holds the
 * same vertices share their accessors. Geometry is written as float
 * accessors, bit-exact (normals not of unit length normalized, with a
 * warning), uint32 indices, POSITION's min / max, 4-byte aligned views with
 * their targets. Image bytes are written verbatim: in a .glb as buffer
 * views, beside a .gltf as files; an image file named by `uri` is found
 * against options->source_path's directory (when set) and embedded or
 * copied beside the output, a missing one left out with a warning naming
 * it (through options->warning_hook). Side files never replace a different
 * file (the copy takes a numbered name). A mesh with no faces, lines or
 * points is left out (its nodes keep no mesh). The write is atomic; every
 * cross reference is checked first (GEO_ERR_INVALID_ARGUMENT). no_normals,
 * no_uvs, no_colors and no_materials drop what they name. */
geo_status geo_scene_write(const char *path, const geo_scene *scene, const geo_write_options *options);

/* Geometry compression of a glTF output, beside geo_write_options.
 * Draco codes each triangle primitive's vertices and triangles as one
 * KHR_draco_mesh_compression stream with *_bits of quantisation (0: 11, 8,
 * 10 as draco_encoder; 1..30) and leaves colours out of those primitives.
 * Meshopt codes every vertex and index buffer view with meshoptimizer's
 * codecs (EXT_meshopt_compression), the views in a fallback buffer that
 * holds no data. `quantize` (KHR_mesh_quantization, not with Draco) stores
 * positions as unsigned shorts on a uniform grid per mesh whose offset and
 * scale go to a child node holding the mesh (the error at most half a grid
 * step, extent / (2^bits - 1) / 2; positions stay float in a file that keeps
 * skins or morph targets), normals as normalized bytes (shorts above 8 bits;
 * with meshopt, bytes through its octahedral filter) and UVs inside [0, 1]
 * as normalized unsigned shorts; bits 0: 14, 8, 12 as gltfpack's -vp -vn
 * -vt (1..16, normals 2..16). The extensions used are also required. An
 * encoder failure fails the write, which leaves no partial output. */
typedef enum geo_gltf_compression {
    GEO_GLTF_COMPRESS_NONE = 0,
    GEO_GLTF_COMPRESS_DRACO,  /* needs GEO_WITH_DRACO */
    GEO_GLTF_COMPRESS_MESHOPT /* needs libmeshoptimizer */
} geo_gltf_compression;
typedef struct geo_gltf_write_options {
    geo_gltf_compression compression;
    bool quantize;
    int position_bits, normal_bits, uv_bits;
} geo_gltf_write_options;
geo_gltf_write_options geo_gltf_write_options_default(void);
/* An impossible combination (Draco with quantize, bits out of range) is
 * GEO_ERR_INVALID_ARGUMENT naming it. */
geo_status geo_gltf_write_options_check(const geo_gltf_write_options *gltf);

/* What a glTF holds that the scene does not model, kept verbatim:
 * animations and skins (their JSON as written), each node's skin and morph
 * weights, each mesh's weights, each primitive's JOINTS_n / WEIGHTS_n and
 * morph targets, and the bytes of every accessor they use. Written back
 * (geo_scene_write_extras) only beside the scene they were read with, its
 * geometry unchanged: they refer to nodes by index and to vertices by
 * order. */
typedef struct geo_scene_extras geo_scene_extras;
/* Reads them from a .gltf / .glb; *out is NULL when it has none. What
 * cannot be kept as bytes (a sparse accessor, a Draco-compressed skinned
 * or morphed primitive, standard input) is GEO_ERR_UNSUPPORTED naming it. */
geo_status geo_scene_extras_read(const char *path, const geo_read_options *options, geo_scene_extras **out);
/* From memory; `name` is used in messages and its directory resolves
 * external buffers (NULL: none can be resolved). */
geo_status geo_scene_extras_read_memory(const void *data, size_t size, const char *name,
                                        const geo_read_options *options, geo_scene_extras **out);
void geo_scene_extras_destroy(geo_scene_extras *extras);
/* What they hold, for messages: "1 animation (Walk), 1 skin (#0), morph
 * targets of 1 mesh (Cube)". */
const char *geo_scene_extras_description(const geo_scene_extras *extras);
/* For a scene whose geometry changes (simplified, new normals or UVs):
 * drops what refers to vertices (skins, skin weights, morph targets and
 * weights, and the animations of morph weights), describing it into
 * `dropped`, and keeps the animations that only move nodes. Returns
 * whether anything is left (the description then names what). */
bool geo_scene_extras_drop_geometry(geo_scene_extras *extras, char *dropped, size_t size);
/* Whether `scene` still has the nodes, meshes and primitives (each with
 * its vertex count, as one glTF primitive) that `extras` refer to; true
 * for NULL extras. */
bool geo_scene_extras_fit(const geo_scene_extras *extras, const geo_scene *scene);
/* geo_scene_write with the extras (NULL: none); GEO_ERR_INVALID_ARGUMENT
 * when they do not fit the scene. */
geo_status geo_scene_write_extras(const char *path, const geo_scene *scene, const geo_scene_extras *extras,
                                  const geo_write_options *options);
/* geo_scene_write_extras with compression (`gltf` NULL: none). */
geo_status geo_scene_write_gltf(const char *path, const geo_scene *scene, const geo_scene_extras *extras,
                                const geo_write_options *options, const geo_gltf_write_options *gltf);
/* geo_mesh_write to a .gltf / .glb (options->format or the extension; any
 * other is GEO_ERR_INVALID_ARGUMENT) with compression (`gltf` NULL: none). */
geo_status geo_mesh_write_gltf(const char *path, const geo_mesh *mesh, const geo_write_options *options,
                               const geo_gltf_write_options *gltf);

/* The node's local matrix (column-major): its matrix, or T * R * S. */
void geo_scene_node_matrix(const geo_scene_node *node, double out[16]);

/* One mesh of every primitive instanced by the nodes of scene `scene_index`
 * (GEO_SCENE_NONE: the default scene, else scene 0, else every root node,
 * else every mesh once untransformed), with the world transform applied to
 * positions and its inverse transpose to normals (re-normalised; winding
 * reversed under mirroring, as geo_mesh_transform does). Each face's material
 * (face_materials) is its primitive's, the scene's materials becoming the
 * mesh's (base colour → Kd and d, emissive → Ke, external image files of the
 * base colour / normal textures → map_Kd / map_bump). A non-finite world
 * matrix is GEO_ERR_INVALID_DATA naming the node. */
geo_status geo_scene_flatten(const geo_scene *scene, int32_t scene_index, geo_mesh **out);

#ifdef __cplusplus
}
#endif

#endif /* GEO_SCENE_H */
