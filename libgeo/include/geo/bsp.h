/* BSP trees (book §12.5–12.6, §13.5): build from any polygon mesh with a
 * choice of splitter heuristics, back-to-front / front-to-back traversal
 * for the painter's algorithm, frustum culling of whole subtrees, and
 * point classification against a solid (closed) mesh's tree.
 *
 * Every node holds the polygons that lie in its plane (both facings); the
 * others are classified against the plane and go to the front or back
 * subtree, split in two when they straddle it (geo_polygon_split, §4.9).
 * Construction is iterative (an explicit work stack), so the depth of the
 * tree never touches the C stack, and it stops with GEO_ERR_LIMIT when the
 * fragments would exceed a memory limit instead of exhausting memory.
 */
#ifndef GEO_BSP_H
#define GEO_BSP_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"
#include "geo/polygon.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum geo_bsp_strategy {
    /* Default. Score = splits * split_weight + |front - back| over up to
     * `candidates` splitter candidates (a seeded sample of the node's
     * polygons), each scored against up to `score_sample` polygons; the
     * lowest score wins. Few splits keep the fragment count low; balance
     * keeps the tree shallow. */
    GEO_BSP_BALANCED = 0,
    GEO_BSP_FIRST = 1,  /* the book's: the first polygon of the node's list */
    GEO_BSP_RANDOM = 2  /* a seeded random polygon of the node's list */
} geo_bsp_strategy;

/* "balanced", "first", "random". geo_bsp_strategy_from_name returns
 * GEO_ERR_INVALID_ARGUMENT for any other name (*out unchanged; the message
 * lists the valid names), as every geo_X_from_name does. */
const char *geo_bsp_strategy_name(geo_bsp_strategy strategy);
geo_status geo_bsp_strategy_from_name(const char *name, geo_bsp_strategy *out);

#define GEO_BSP_DEFAULT_CANDIDATES 24
#define GEO_BSP_DEFAULT_SPLIT_WEIGHT 8.0f
#define GEO_BSP_DEFAULT_SCORE_SAMPLE 1024
#define GEO_BSP_DEFAULT_MEMORY_LIMIT ((uint64_t)1 << 30) /* 1 GiB */
#define GEO_BSP_DEFAULT_MAX_DEPTH 100000

typedef struct geo_bsp_options {
    geo_bsp_strategy strategy;
    uint64_t seed;          /* random and balanced sampling; same seed, same tree */
    uint32_t candidates;    /* balanced: splitters tried per node (0: GEO_BSP_DEFAULT_CANDIDATES) */
    float split_weight;     /* balanced: k in splits * k + |front - back| (0: GEO_BSP_DEFAULT_SPLIT_WEIGHT) */
    uint32_t score_sample;  /* balanced: polygons scored per candidate (0: GEO_BSP_DEFAULT_SCORE_SAMPLE) */
    double epsilon;         /* plane thickness (0: geo_plane_tolerance of the mesh diagonal; never below 1e-12 of
                             * the largest coordinate, which rounding reaches; CSG: see geo_csg) */
    uint64_t memory_limit;  /* bytes of fragments, nodes and work lists (0: GEO_BSP_DEFAULT_MEMORY_LIMIT) */
    uint32_t max_depth;     /* GEO_ERR_LIMIT past this depth (0: GEO_BSP_DEFAULT_MAX_DEPTH) */
} geo_bsp_options;
geo_bsp_options geo_bsp_options_default(void);

typedef struct geo_bsp_stats {
    uint32_t input_polygons; /* faces of the mesh that had an area */
    uint32_t degenerate;     /* faces dropped: no area */
    uint32_t nonplanar;      /* faces off their plane by more than epsilon: ear-clipped first */
    uint32_t nodes;
    uint32_t fragments;      /* polygons stored in the tree */
    uint32_t splits;         /* polygons split in two */
    double growth;           /* fragments / input_polygons */
    uint32_t max_depth;      /* deepest node (root = 1) */
    double mean_leaf_depth;  /* mean depth of the nodes without children */
    uint64_t memory_bytes;   /* peak bytes of fragments, nodes and work lists */
    double seconds;          /* CPU time of the build */
} geo_bsp_stats;

typedef struct geo_bsp geo_bsp;

/* Builds the tree of a polygon mesh (faces of any size; attributes are
 * carried into the fragments and interpolated at splits). */
geo_status geo_bsp_build(const geo_mesh *mesh, const geo_bsp_options *options, geo_bsp **out,
                         geo_bsp_stats *stats);
void geo_bsp_destroy(geo_bsp *bsp);

uint32_t geo_bsp_fragment_count(const geo_bsp *bsp);
/* Fragment f: its corners, and the mesh face it came from. */
const geo_poly_vertex *geo_bsp_fragment(const geo_bsp *bsp, uint32_t fragment, uint32_t *corner_count,
                                        uint32_t *source_face);

/* Drawing order for an eye point (§12.5.2): at each node, the subtree on
 * the far side of the plane first, then the node's polygons, then the near
 * side. `order` receives fragment indices (room for geo_bsp_fragment_count);
 * *count the number written. front_to_back reverses the order (for early-z).
 * With a frustum (8 corner points, or NULL), subtrees whose region cannot
 * meet it are skipped (§13.5): when all corners are on one side of a node's
 * plane, the other side and the node's own polygons are culled. */
geo_status geo_bsp_order(const geo_bsp *bsp, const double eye[3], bool front_to_back, const double (*frustum)[3],
                         uint32_t *order, uint32_t *count);

/* A mesh of the given fragments in the given order (one face per fragment,
 * unshared vertices with the fragments' attributes). order NULL: all, in
 * storage order. */
geo_status geo_bsp_fragments_mesh(const geo_bsp *bsp, const uint32_t *order, uint32_t count, geo_mesh **out);

/* Point classification against the tree of a closed, outward-facing mesh:
 * GEO_SIDE_BACK inside, GEO_SIDE_FRONT outside, GEO_SIDE_ON on the surface
 * (within the tree's epsilon). */
geo_side geo_bsp_classify_point(const geo_bsp *bsp, const double p[3]);

/* ---- CSG on solid BSP trees (csg.js's clip-and-invert) ------------------ */

typedef enum geo_csg_op { GEO_CSG_UNION = 0, GEO_CSG_INTERSECTION = 1, GEO_CSG_DIFFERENCE = 2 } geo_csg_op;
typedef enum geo_csg_backend { GEO_CSG_BSP = 0, GEO_CSG_CGAL = 1 } geo_csg_backend;

/* "union", "intersection", "difference"; and "bsp", "cgal". from_name:
 * GEO_ERR_INVALID_ARGUMENT for any other name. */
const char *geo_csg_op_name(geo_csg_op op);
geo_status geo_csg_op_from_name(const char *name, geo_csg_op *out);
const char *geo_csg_backend_name(geo_csg_backend backend);
geo_status geo_csg_backend_from_name(const char *name, geo_csg_backend *out);

typedef struct geo_csg_options {
    geo_csg_backend backend;  /* 0: the BSP algorithm */
    geo_bsp_options bsp;      /* tree options (strategy, limits) */
} geo_csg_options;

typedef struct geo_csg_stats {
    uint32_t polygons_a, polygons_b, polygons_out;
    double volume_a, volume_b, volume_out;
    double seconds;
} geo_csg_stats;

/* A op B for closed, oriented meshes (inward-facing ones are turned
 * outward); an open mesh is GEO_ERR_INVALID_DATA naming it. The result is a
 * closed, consistently oriented polygon mesh (triangulate it for a triangle
 * mesh), positions only. The CGAL backend (corefinement, exact) triangulates
 * the operands first.
 *
 * The BSP backend cuts with a plane thickness relative to the smaller
 * operand's diagonal (1e-7 of it first; options->bsp.epsilon > 0: that one
 * only), then welds the fragments and splits their T-junctions (§8.6: the
 * result's edges are the operands' edges and crossings). A result that is
 * not a closed solid of a possible volume is made again at up to three
 * other thicknesses (up to GEO_PLANE_RELATIVE_EPSILON of that diagonal). It
 * never returns a wrong solid silently:
 *   GEO_ERR_LIMIT         the operands' scales differ past what doubles
 *                         resolve (the thickness the smaller needs is
 *                         below the rounding of the larger's coordinates,
 *                         e.g. 1e-30 against 1; ratios up to 1e6 work);
 *   GEO_ERR_INVALID_DATA  the result is not a closed, oriented solid, or
 *                         its volume is outside what the operation can give,
 *                         at every thickness tried (nearly coincident faces).
 * Both messages suggest the cgal backend. */
geo_status geo_csg(geo_csg_op op, const geo_mesh *a, const geo_mesh *b, const geo_csg_options *options,
                   geo_mesh **out, geo_csg_stats *stats);

#ifdef __cplusplus
}
#endif

#endif /* GEO_BSP_H */
