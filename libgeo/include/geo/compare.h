/* Mesh comparison: symmetric Hausdorff, mean and RMS surface distance (the
 * Metro measure of Cignoni et al.), normal flips and manifoldness.
 *
 * Each surface is sampled densely (area-proportional, stratified, seeded)
 * plus its vertices, and every sample's distance to the other surface is
 * found with an AABB tree over its triangles. */
#ifndef GEO_COMPARE_H
#define GEO_COMPARE_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct geo_compare_options {
    uint32_t samples; /* surface samples per mesh; 0: 1,000,000 */
    /* Worker threads, 0: every core; the figures have the same bits for any
     * count. In what was padding, so the struct keeps its 16 bytes (returned
     * in registers by geo_compare_options_default) and seed its offset. */
    uint32_t threads;
    uint64_t seed;
} geo_compare_options;
geo_compare_options geo_compare_options_default(void);

typedef struct geo_compare_stats {
    double hausdorff;        /* max of the two one-sided maxima */
    double hausdorff_a_to_b; /* max over samples of A of the distance to B */
    double hausdorff_b_to_a;
    double mean;             /* mean of both one-sided means */
    double rms;              /* sqrt of the mean of both one-sided mean squares */
    double diag;             /* bounding-box diagonal of A */
    double hausdorff_rel, mean_rel, rms_rel; /* divided by diag */
    uint32_t flips;          /* faces of B facing against the closest point of A */
    bool manifold_a, manifold_b;
    uint32_t samples_a, samples_b;
    double seconds;
} geo_compare_stats;

geo_status geo_mesh_compare(const geo_mesh *a, const geo_mesh *b, const geo_compare_options *options,
                            geo_compare_stats *out);

/* Nearest-point queries on a triangle mesh, for callers that need them. */
typedef struct geo_mesh_bvh geo_mesh_bvh;
geo_status geo_mesh_bvh_create(const geo_mesh *mesh, geo_mesh_bvh **out);
void geo_mesh_bvh_destroy(geo_mesh_bvh *bvh);
/* Distance from p to the surface; *triangle receives the closest triangle
 * (index into the fan triangulation, in face order), closest[3] the point. */
double geo_mesh_bvh_nearest(const geo_mesh_bvh *bvh, const float p[3], uint32_t *triangle, float closest[3]);

#ifdef __cplusplus
}
#endif

#endif /* GEO_COMPARE_H */
