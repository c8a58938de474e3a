/* geo_mesh: an indexed polygon mesh, structure of arrays, GPU-ready (book §8.1).
 *
 * Vertices live once in `positions` (xyz), with optional per-vertex `normals`
 * (xyz), `uvs` (uv) and `colors` (rgba). Faces index vertices with 32-bit
 * indices in CSR form: face f has corners indices[face_offsets[f] ..
 * face_offsets[f+1]). face_offsets always has face_count + 1 entries and
 * face_offsets[0] == 0; a triangle mesh is the case where every face has 3
 * corners (geo_mesh_is_triangles). Polylines (OBJ `l`) and points (OBJ `p`)
 * are separate primitive lists over the same vertices.
 *
 * The arrays are owned by the mesh and may be read and written directly;
 * change their lengths only through the functions below, which keep the
 * capacities consistent.
 */
#ifndef GEO_MESH_H
#define GEO_MESH_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Optional per-vertex attributes, as a bit set. */
enum {
    GEO_ATTR_NORMAL = 1u << 0,
    GEO_ATTR_UV = 1u << 1,
    GEO_ATTR_COLOR = 1u << 2
};

#define GEO_NO_MATERIAL UINT32_MAX

/* A named, contiguous range of faces (OBJ `g` / `o`). */
typedef struct geo_group {
    char *name;
    uint32_t first_face;
    uint32_t face_count;
} geo_group;

/* A surface material (OBJ's MTL subset that renderers use). Texture map
 * fields are paths as written in the file, NULL when absent. */
typedef struct geo_material {
    char *name;
    float ambient[3];   /* Ka */
    float diffuse[3];   /* Kd */
    float specular[3];  /* Ks */
    float emissive[3];  /* Ke */
    float shininess;    /* Ns */
    float opacity;      /* d (or 1 - Tr) */
    float ior;          /* Ni */
    int illum;          /* illumination model */
    char *map_ambient;  /* map_Ka */
    char *map_diffuse;  /* map_Kd */
    char *map_specular; /* map_Ks */
    char *map_shininess;/* map_Ns */
    char *map_opacity;  /* map_d */
    char *map_bump;     /* map_bump / bump */
} geo_material;

typedef struct geo_mesh {
    uint32_t vertex_count;
    float *positions; /* 3 * vertex_count */
    float *normals;   /* 3 * vertex_count, or NULL */
    float *uvs;       /* 2 * vertex_count, or NULL */
    float *colors;    /* 4 * vertex_count (rgba, 0..1), or NULL */
    /* For each vertex, the index of the position it was made from when a
     * reader welded separate position/uv/normal indices into unique vertices
     * (OBJ v/vt/vn triples, §8.2); vertices sharing a value share a position
     * in the source file. NULL when vertices map 1:1 to the source. */
    uint32_t *vertex_origin;

    uint32_t face_count;
    uint32_t *face_offsets; /* face_count + 1 */
    uint32_t *indices;      /* face_offsets[face_count] */
    uint32_t *face_materials; /* face_count material ids (or GEO_NO_MATERIAL), or NULL */
    uint32_t *face_smoothing; /* face_count smoothing group ids (OBJ `s`, 0 = off), or NULL */

    uint32_t line_count;      /* polylines */
    uint32_t *line_offsets;   /* line_count + 1 */
    uint32_t *line_indices;   /* line_offsets[line_count] */
    uint32_t point_count;
    uint32_t *point_indices;  /* point_count */

    uint32_t group_count;
    geo_group *groups;
    uint32_t material_count;
    geo_material *materials;
    char *material_library; /* OBJ `mtllib` file name, or NULL */

    /* Capacities, in elements of the arrays above; maintained by libgeo. */
    uint32_t vertex_capacity, face_capacity, index_capacity;
    uint32_t line_capacity, line_index_capacity, point_capacity;
    uint32_t group_capacity, material_capacity;
    const geo_allocator *allocator;
} geo_mesh;

/* ---- lifetime ---------------------------------------------------------- */

/* An empty mesh (0 vertices, 0 faces, face_offsets = {0}). `allocator` may be NULL. */
geo_status geo_mesh_create(const geo_allocator *allocator, geo_mesh **out);
void geo_mesh_destroy(geo_mesh *mesh);
geo_status geo_mesh_copy(const geo_mesh *mesh, geo_mesh **out);
/* Removes all vertices, faces, lines, points, groups and materials; keeps memory. */
void geo_mesh_clear(geo_mesh *mesh);

/* ---- building ---------------------------------------------------------- */

geo_status geo_mesh_reserve(geo_mesh *mesh, uint32_t vertices, uint32_t faces, uint32_t indices);
/* Allocates (zero-filled) the attribute arrays named in `attributes` that the mesh lacks. */
geo_status geo_mesh_enable_attributes(geo_mesh *mesh, unsigned attributes);
/* Frees the attribute arrays named in `attributes`. */
void geo_mesh_drop_attributes(geo_mesh *mesh, unsigned attributes);
/* Bit set of the attributes the mesh has. */
unsigned geo_mesh_attributes(const geo_mesh *mesh);
/* Appends `count` vertices; their attribute values are zero and positions
 * must be filled by the caller. *first receives the index of the first one. */
geo_status geo_mesh_add_vertices(geo_mesh *mesh, uint32_t count, uint32_t *first);
/* Appends one vertex with the given position (attributes zeroed). */
geo_status geo_mesh_add_vertex(geo_mesh *mesh, float x, float y, float z, uint32_t *index);
/* Appends one face of `corner_count` >= 3 corners. Indices are checked against vertex_count. */
geo_status geo_mesh_add_face(geo_mesh *mesh, const uint32_t *corners, uint32_t corner_count);
/* Appends `face_count` faces of `corners_per_face` corners each from a flat index array. */
geo_status geo_mesh_add_faces(geo_mesh *mesh, const uint32_t *indices, uint32_t face_count,
                              uint32_t corners_per_face);
geo_status geo_mesh_add_line(geo_mesh *mesh, const uint32_t *vertices, uint32_t vertex_count);
geo_status geo_mesh_add_point(geo_mesh *mesh, uint32_t vertex);
/* Starts a group at the current face count; faces added afterwards belong to it. */
geo_status geo_mesh_begin_group(geo_mesh *mesh, const char *name);
/* Adds a material (copying the struct and its strings); *index receives its id. */
geo_status geo_mesh_add_material(geo_mesh *mesh, const geo_material *material, uint32_t *index);
/* The material defaults: grey diffuse, opaque, no maps. */
void geo_material_init(geo_material *material);
/* Gives the mesh a face_materials array (every face GEO_NO_MATERIAL) if it
 * has none, for assigning materials to faces already built. */
geo_status geo_mesh_enable_face_materials(geo_mesh *mesh);

/* Appends all of `src` to `dst`, offsetting indices; groups and materials are
 * carried over (materials with equal names are merged). Attributes present in
 * only one mesh are zero-filled in the other's vertices. */
geo_status geo_mesh_append(geo_mesh *dst, const geo_mesh *src);

/* ---- queries ----------------------------------------------------------- */

static inline uint32_t geo_mesh_face_size(const geo_mesh *mesh, uint32_t face)
{
    return mesh->face_offsets[face + 1] - mesh->face_offsets[face];
}
static inline const uint32_t *geo_mesh_face(const geo_mesh *mesh, uint32_t face)
{
    return mesh->indices + mesh->face_offsets[face];
}
/* True when every face has exactly 3 corners (also for an empty mesh). */
bool geo_mesh_is_triangles(const geo_mesh *mesh);
/* Number of triangles a fan triangulation of every face produces. */
uint64_t geo_mesh_triangle_count(const geo_mesh *mesh);

typedef struct geo_bounds {
    float min[3], max[3];
    float center[3]; /* bounding sphere centre */
    float radius;    /* bounding sphere radius (Ritter's, grown to contain every point) */
} geo_bounds;
/* Bounds of the vertices referenced or not; an empty mesh gives min = max = 0, radius 0. */
void geo_mesh_bounds(const geo_mesh *mesh, geo_bounds *out);
/* Length of the bounding box diagonal. */
double geo_mesh_diagonal(const geo_mesh *mesh);

/* Total surface area (faces fan-triangulated), in double precision. */
double geo_mesh_area(const geo_mesh *mesh);
/* Signed volume by the divergence theorem; meaningful for closed, consistently
 * oriented meshes (positive when faces wind counter-clockwise seen from outside). */
double geo_mesh_volume(const geo_mesh *mesh);

/* Checks that every index is < vertex_count, offsets are monotone and every
 * position is finite. Returns GEO_ERR_INVALID_DATA with a message naming the
 * first offending face or vertex. Every algorithm calls it on untrusted input. */
geo_status geo_mesh_check(const geo_mesh *mesh);

/* Topology report (counts over faces; lines and points are not part of it). */
typedef struct geo_mesh_report {
    uint32_t vertices, faces;
    uint64_t edges;              /* unique undirected edges */
    uint64_t boundary_edges;     /* edges used by exactly one face */
    uint64_t nonmanifold_edges;  /* edges used by more than two faces */
    uint64_t inconsistent_edges; /* interior edges whose two faces traverse it in the same direction */
    uint32_t nonmanifold_vertices; /* vertices whose incident faces form more than one fan */
    uint32_t unreferenced_vertices;
    uint32_t degenerate_faces;   /* repeated corner index or zero area */
    uint32_t duplicate_faces;    /* same vertex set as an earlier face */
    uint32_t components;         /* connected components of faces (by shared vertices) */
    int64_t euler;               /* V - E + F over referenced vertices */
    bool closed;                 /* no boundary and no non-manifold edge */
    bool manifold;               /* no non-manifold edge or vertex */
    bool oriented;               /* no inconsistent edge */
} geo_mesh_report;
geo_status geo_mesh_validate(const geo_mesh *mesh, geo_mesh_report *out);

/* ---- processing -------------------------------------------------------- */

/* Replaces every face of more than 3 corners by a fan from its first corner
 * (valid for convex faces, §4.13); groups' face ranges are updated. */
geo_status geo_mesh_triangulate_fan(geo_mesh *mesh);

typedef struct geo_weld_options {
    /* 0: merge vertices whose position and attributes are bit-identical.
     * > 0: merge vertices whose positions lie within epsilon (and whose
     * attributes lie within epsilon, unless positions_only). */
    float epsilon;
    bool positions_only; /* ignore attributes when deciding (keeps the first vertex's) */
    bool keep_degenerate; /* keep faces that collapse (default: drop them) */
} geo_weld_options;
geo_weld_options geo_weld_options_default(void);

typedef struct geo_weld_stats {
    uint32_t vertices_before, vertices_after;
    uint32_t faces_dropped; /* faces that became degenerate */
} geo_weld_stats;
/* Merges duplicate vertices. If `remap` is non-NULL it receives, for every old
 * vertex, its new index (array of the old vertex_count). Exact mode treats
 * -0 and +0 as equal. Faces left with fewer than 3 distinct consecutive
 * corners are dropped (faces_dropped); groups, materials and smoothing
 * follow. */
geo_status geo_mesh_weld(geo_mesh *mesh, const geo_weld_options *options, uint32_t *remap,
                         geo_weld_stats *stats);

/* Drops vertices no face, line or point references, compacting the arrays.
 * `remap` (old vertex_count entries) gets UINT32_MAX for dropped vertices. */
geo_status geo_mesh_remove_unreferenced(geo_mesh *mesh, uint32_t *remap);

typedef enum geo_normal_weight {
    GEO_NORMAL_WEIGHT_AREA = 0,  /* face normal weighted by face area */
    GEO_NORMAL_WEIGHT_ANGLE = 1, /* by the corner angle (Thürmer–Wüthrich) */
    GEO_NORMAL_WEIGHT_UNIFORM = 2
} geo_normal_weight;

typedef struct geo_normal_options {
    geo_normal_weight weight;
    /* Faces meeting at a vertex with normals more than this many degrees apart
     * do not share a normal: the vertex is split so both sides stay sharp.
     * 0 means smooth everywhere (no splitting). */
    float crease_angle_degrees;
} geo_normal_options;
geo_normal_options geo_normal_options_default(void);
/* "area", "angle", "uniform"; from_name: GEO_ERR_INVALID_ARGUMENT naming the
 * valid names, as every geo_X_from_name does. */
const char *geo_normal_weight_name(geo_normal_weight weight);
geo_status geo_normal_weight_from_name(const char *name, geo_normal_weight *out);

/* Computes per-vertex normals (allocating `normals` if needed). Vertices at
 * the same position share a normal even when split by uv or colour seams.
 * With a crease angle, vertices on creases are duplicated, so vertex_count
 * may grow. */
geo_status geo_mesh_compute_normals(geo_mesh *mesh, const geo_normal_options *options);

/* Unit normal of every face by Newell's method, into out[3 * face_count];
 * degenerate faces get (0, 0, 0). */
void geo_mesh_face_normals(const geo_mesh *mesh, float *out);

/* Applies the column-major 4x4 matrix to positions, and its inverse transpose
 * to normals (re-normalised, §7.11). Reverses face winding when the matrix
 * mirrors (negative determinant), so faces keep facing outwards. */
geo_status geo_mesh_transform(geo_mesh *mesh, const float matrix[16]);

/* Reverses the corner order of every face (and negates normals). */
void geo_mesh_flip(geo_mesh *mesh);

#ifdef __cplusplus
}
#endif

#endif /* GEO_MESH_H */
