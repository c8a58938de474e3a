/* Level of detail by edge collapse (book §13.8, Figures 144–145).
 *
 * Edges are collapsed cheapest first, the cost being the quadric error metric
 * of Garland and Heckbert (1997): each vertex accumulates the planes of its
 * faces (each face weighing the same down to 1/32 of the input, which keeps
 * creases, tips and thin parts; area-weighted for coarser targets or with
 * attribute weights), and a collapse costs the summed squared distance of
 * its new position to those planes. In GEO_LOD_COLLAPSE mode the new vertex
 * goes to the position minimising that error (solving the 3x3 system), which
 * compensates the volume loss the book warns about; GEO_LOD_HALFEDGE moves
 * one vertex onto the other (the book's vertex removal), so every surviving
 * vertex keeps its original data — what progressive meshes need.
 *
 * With attribute weights, uv, normal and colour error enter the quadric
 * (Hoppe 1999), so collapses keep where attributes change.
 *
 * Collapses that would flip a face by more than 90°, make an edge or vertex
 * non-manifold, or fold the mesh are rejected. Boundaries are kept by
 * perpendicular constraint planes (or locked). Vertices that share a
 * position (texture, normal and colour seams, material boundaries: Hoppe's
 * wedges) are classified as meshoptimizer does: a position with two wedges
 * whose open edges pair up is a seam, and moves only along the seam
 * together with its twin (both sides pass every test or neither collapses),
 * each side keeping its own attributes, interpolated along the seam; seam
 * end points, junctions and anything more complex never move. No collapse
 * runs across a seam, and the link condition is also tested on the surface
 * welded by position, so that surface keeps its boundary and non-manifold
 * edges (no cracks, no slivers).
 */
#ifndef GEO_LOD_H
#define GEO_LOD_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum geo_lod_mode {
    GEO_LOD_COLLAPSE = 0, /* edge collapse to the optimal position (Figure 144) */
    GEO_LOD_HALFEDGE = 1  /* vertex removal onto a neighbour (Figure 145) */
} geo_lod_mode;

typedef struct geo_lod_options {
    geo_lod_mode mode;
    /* Stop at this many triangles (0: not a criterion). */
    uint64_t target_triangles;
    /* Or at this fraction of the input triangles (0: not a criterion). */
    double target_ratio;
    /* Or before the first collapse whose error exceeds this fraction of the
     * bounding-box diagonal (0: no limit). With several criteria the first
     * reached stops. With none, the ratio defaults to 0.5. */
    double max_error;
    bool lock_border;        /* boundary vertices never move (default: constrained by planes) */
    float border_weight;     /* weight of the boundary constraint planes; 0: 10 */
    bool keep_seams_free;    /* treat split vertices as unrelated (seams may tear open; off by default) */
    /* Attribute error in the quadric (Garland & Heckbert 1998, Hoppe 1999):
     * weights of the uv, normal and colour error, {uv, normal, color}. A
     * weight w counts an attribute difference of the attribute's range (the
     * largest of its components' ranges over the mesh) like a distance of
     * sqrt(w) bounding-box diagonals; 0 leaves the attribute out (it is
     * still interpolated). In collapse mode the new vertex takes each
     * attribute's best value for its position; in halfedge mode the
     * survivor keeps its own and the error is measured with them. */
    float attribute_weights[3];
} geo_lod_options;
geo_lod_options geo_lod_options_default(void);
/* "collapse", "halfedge"; from_name: GEO_ERR_INVALID_ARGUMENT naming the
 * valid names, as every geo_X_from_name does. */
const char *geo_lod_mode_name(geo_lod_mode mode);
geo_status geo_lod_mode_from_name(const char *name, geo_lod_mode *out);

typedef struct geo_lod_stats {
    uint64_t triangles_in, triangles_out;
    uint64_t triangles_target; /* the count aimed at (0: an error limit only); ending above it with no
                                * error limit means every collapse left was refused */
    uint32_t vertices_in, vertices_out;
    uint32_t collapses;
    uint32_t rejected_flip, rejected_topology; /* candidate collapses refused */
    uint32_t repaired_folds;                   /* faces turned against the source, fixed by an edge swap */
    uint32_t locked_vertices;                  /* vertices that never move: seam ends and junctions, non-manifold
                                                * ones (and, with lock_border, boundary vertices) */
    double error;          /* largest collapse error (absolute distance, RMS to the quadric's planes) */
    double error_relative; /* error / bounding-box diagonal */
    double seconds;
} geo_lod_stats;

/* Simplifies `mesh` in place. Polygons are fan-triangulated first; the result
 * is a triangle mesh with unreferenced vertices removed. Groups keep their
 * (shrunken) face ranges, face materials are kept, lines and points dropped.
 * `stats` may be NULL. */
geo_status geo_lod_simplify(geo_mesh *mesh, const geo_lod_options *options, geo_lod_stats *stats);

/* One simplification pass writing several levels: out[i] receives a new mesh
 * at target ratio ratios[i] (ratios in decreasing order, each in (0, 1]).
 * stats[i] may be NULL (stats may be NULL). */
geo_status geo_lod_simplify_levels(const geo_mesh *mesh, const geo_lod_options *options, const double *ratios,
                                   uint32_t count, geo_mesh **out, geo_lod_stats *stats);

/* A progressive mesh (Hoppe 1996) in vertex-collapse form: vertices ordered
 * so that level n keeps vertices [0, n); collapse_to[v] (< v) is where v goes
 * when it is removed; triangles ordered by the level at which they vanish.
 * Drawing at n vertices: map every index through collapse_to until it is
 * < n, and draw the first triangle_count(n) triangles. Built in halfedge
 * mode, so every vertex keeps its original attributes (geomorphs interpolate
 * between a vertex and its collapse target). */
typedef struct geo_progressive_mesh {
    geo_mesh *mesh;          /* all vertices, reordered; all triangles, reordered */
    uint32_t *collapse_to;   /* vertex_count entries; collapse_to[v] == v for the base vertices */
    uint32_t *face_level;    /* per triangle: the vertex count below which it disappears */
    uint32_t base_vertices;  /* vertices of the coarsest level */
} geo_progressive_mesh;

geo_status geo_lod_progressive(const geo_mesh *mesh, const geo_lod_options *options, geo_progressive_mesh **out,
                               geo_lod_stats *stats);
/* Triangles of level `vertex_count` (the count of faces whose level is below
 * it), the level rounded as geo_progressive_extract does. */
uint32_t geo_progressive_triangle_count(const geo_progressive_mesh *pm, uint32_t vertex_count);
/* Extracts level `vertex_count` as a standalone mesh. A level that would
 * split the twin collapses of a seam (two removed vertices at one position)
 * is taken one vertex finer, so no level has a seam half collapsed. */
geo_status geo_progressive_extract(const geo_progressive_mesh *pm, uint32_t vertex_count, geo_mesh **out);
/* Frees the progressive mesh, which with its arrays comes from its mesh's
 * allocator (the arrays sized by the mesh's vertex and face counts, so those
 * must not change while it lives). */
void geo_progressive_destroy(geo_progressive_mesh *pm);

/* The .pm text format of a progressive mesh: "geopm 1", "vertices N base B
 * triangles T", then per vertex "v x y z collapse_to" and per triangle
 * "f a b c level" (0-based). geo_pm_write writes it; geo_pm_read parses and
 * validates it (collapse targets below their vertex, triangle levels
 * ascending, indices in range), its errors naming file:line, the result
 * allocated with `allocator` (NULL: the C library). Free it with
 * geo_progressive_destroy. */
geo_status geo_pm_write(const geo_progressive_mesh *pm, const char *path);
geo_status geo_pm_read(const char *path, const geo_allocator *allocator, geo_progressive_mesh **out);

#ifdef __cplusplus
}
#endif

#endif /* GEO_LOD_H */
