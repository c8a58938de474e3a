/* Bicubic Bézier patches (book §8.12, §8.14): read from .bpt and Newell's
 * indexed teaset format, tessellated uniformly by row-wise forward
 * differencing (or a direct method) or adaptively by a flatness tolerance.
 * Curved PN triangles over a triangle mesh are in geo/pn.h.
 *
 * The tessellation is watertight: a vertex on an edge shared by two
 * patches is evaluated from that edge's own control points only, by an
 * expression that gives the same bits whichever way a side runs along the
 * edge, so both sides get bit-identical positions, which are then merged
 * into one vertex.
 *
 * Entry points: geo_patch_set_create / _destroy / _read / _read_memory /
 * _write_bpt / _example, geo_patch_evaluate, geo_patch_set_estimate,
 * geo_patch_set_tessellate, geo_patch_grid / geo_patch_grids.
 */
#ifndef GEO_PATCH_H
#define GEO_PATCH_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/curve.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- bicubic Bézier patches ------------------------------------------------- */

/* control[(p * 16 + i * 4 + j) * 3 + c] is P_ij of patch p: i runs along u, j along v. */
typedef struct geo_patch_set {
    uint32_t patch_count;
    double *control;
    const geo_allocator *allocator;
} geo_patch_set;

/* An empty set with room for `patch_count` patches (control points zeroed). */
geo_status geo_patch_set_create(const geo_allocator *allocator, uint32_t patch_count, geo_patch_set **out);
void geo_patch_set_destroy(geo_patch_set *set);

/* Reads either format, told apart by content: `.bpt` (a patch count, then per
 * patch a "3 3" degree line and 16 "x y z" lines) or Newell's teaset format
 * (a patch count, that many lines of 16 comma-separated 1-based indices, a
 * vertex count, that many "x,y,z" lines). Errors name "path:line". */
geo_status geo_patch_set_read(const char *path, const geo_allocator *allocator, geo_patch_set **out);
geo_status geo_patch_set_read_memory(const void *data, size_t size, const char *name,
                                     const geo_allocator *allocator, geo_patch_set **out);

/* P(u, v) and its unit normal (∂P/∂u × ∂P/∂v, with the degenerate-corner
 * fallback described below); normal may be NULL. */
void geo_patch_evaluate(const geo_patch_set *set, uint32_t patch, double u, double v, double position[3],
                        double normal[3]);

typedef struct geo_tessellate_options {
    /* Uniform: level x level quads per patch (split into triangles). */
    uint32_t level;
    /* > 0: adaptive instead; each patch direction gets the smallest step count
     * whose flatness bound (Filip et al. 1986, from the control net's second
     * differences) keeps the triangles within `tolerance` of the surface.
     * Counts are made equal across shared edges, so the result stays
     * watertight. `level` then caps the count (0: 256). */
    double tolerance;
    geo_eval_method method;  /* uniform only; default forward differencing */
    bool no_normals;         /* skip normals */
    bool uvs;                /* per-patch (u, v); a vertex shared by patches keeps the first one's */
    bool no_weld;            /* keep every patch's vertices separate (shared edges still bit-identical) */
    bool quads;              /* quads instead of triangle pairs */
    /* Faces wind counter-clockwise around ∂P/∂u × ∂P/∂v; flip reverses
     * winding and normals (Newell's tea set needs it: its patches face inwards). */
    bool flip;
    uint64_t max_vertices;   /* refuse larger outputs before allocating; 0: 2^28 */
    /* Bytes of the output mesh and working memory, estimated from the step
     * counts before anything big is allocated; over it GEO_ERR_LIMIT with
     * the estimate in the message. 0: GEO_MEMORY_LIMIT_DEFAULT (1 GiB). */
    uint64_t memory_limit;
} geo_tessellate_options;
geo_tessellate_options geo_tessellate_options_default(void);

typedef struct geo_tessellate_stats {
    uint64_t points_evaluated;   /* grid points before welding */
    uint32_t vertices, faces;
    uint32_t degenerate_faces_dropped; /* faces collapsed by a degenerate patch edge */
    uint32_t degenerate_normals;       /* points where ∂P/∂u × ∂P/∂v vanished */
    uint32_t min_steps, max_steps;     /* per-direction step counts used */
    double seconds;                    /* CPU time of the evaluation */
} geo_tessellate_stats;

/* Output vertex count of a uniform tessellation before welding (patches * (level+1)^2,
 * UINT64_MAX when that does not fit). */
uint64_t geo_patch_set_estimate(const geo_patch_set *set, uint32_t level);

/* Tessellates the patches into a new mesh. Normals: at a corner where a
 * patch edge collapses to a point (teapot lid and bottom) the cross product
 * vanishes; the normal is then taken a short way (1e-3 in u and v) inside
 * the patch, which converges to the limit normal, and merged vertices
 * average their patches' normals. Level 0, or an output over max_vertices
 * or memory_limit, fails before anything is allocated (an adaptive plan
 * first takes 8 bytes per patch). */
geo_status geo_patch_set_tessellate(const geo_patch_set *set, const geo_tessellate_options *options,
                                    geo_mesh **out, geo_tessellate_stats *stats);

/* The (nu+1) x (nv+1) grid of points of one patch into positions
 * (row k = v index contiguous: positions[(k * (nu+1) + i) * 3]), exactly as
 * the tessellator computes it, border included; no allocation. For
 * benchmarks and for callers that build their own meshes. Forward
 * differencing runs down the rows for all columns at once, restarted from
 * the exact polynomial every nv/16 rows (64 to 256); the border is
 * evaluated directly, bit-identical to any neighbour's. */
geo_status geo_patch_grid(const geo_patch_set *set, uint32_t patch, uint32_t nu, uint32_t nv, geo_eval_method method,
                          float *positions);
/* The grids of patches first..first+count-1, each (nu+1) x (nv+1) x 3 floats
 * right after the previous one, bit-identical to geo_patch_grid's; the
 * per-step tables are computed once for all of them (at small N they cost
 * as much as a patch). */
geo_status geo_patch_grids(const geo_patch_set *set, uint32_t first, uint32_t count, uint32_t nu, uint32_t nv,
                           geo_eval_method method, float *positions);

/* Writes the patches as a .bpt file (atomically). */
geo_status geo_patch_set_write_bpt(const char *path, const geo_patch_set *set);

/* A built-in example: a wavy 2x2 patch sheet (4 patches with C1 joins) so
 * demos work without data files. */
geo_status geo_patch_set_example(const geo_allocator *allocator, geo_patch_set **out);

#ifdef __cplusplus
}
#endif

#endif /* GEO_PATCH_H */
