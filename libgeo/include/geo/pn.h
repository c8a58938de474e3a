/* Curved PN triangles (book §8.13; Vlachos et al. 2001): a cubic triangle
 * patch and a quadratic normal field over each triangle of a mesh, from its
 * corner positions and normals, tessellated by forward differencing.
 *
 * The tessellation is watertight: a point on an edge shared by two
 * triangles is evaluated from that edge's own corners only, in a canonical
 * orientation, so both sides get bit-identical positions, which are then
 * merged into one vertex.
 *
 * Entry points: geo_pn_control_points, geo_pn_evaluate, geo_pn_grid,
 * geo_pn_tessellate.
 */
#ifndef GEO_PN_H
#define GEO_PN_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct geo_pn_options {
    uint32_t level;       /* segments per edge, >= 1 */
    bool linear_normals;  /* interpolate normals linearly instead of the quadratic field */
    bool no_normals;
    uint64_t max_vertices; /* 0: 2^28 */
    /* Bytes of the output mesh and working memory, estimated from the level
     * and the triangle count before anything is allocated; over it
     * GEO_ERR_LIMIT with the estimate in the message. 0:
     * GEO_MEMORY_LIMIT_DEFAULT (1 GiB). */
    uint64_t memory_limit;
} geo_pn_options;
geo_pn_options geo_pn_options_default(void);

typedef struct geo_pn_stats {
    uint32_t triangles_in;
    uint64_t points_evaluated;
    uint32_t vertices, faces;
    double seconds;
} geo_pn_stats;

/* One PN triangle: the 10 cubic control points in the order b300, b030,
 * b003, b210, b120, b021, b012, b102, b201, b111 and the 6 quadratic normal
 * coefficients n200, n020, n002, n110, n011, n101. */
typedef struct geo_pn_triangle {
    double b[10][3];
    double n[6][3];
} geo_pn_triangle;

/* Control points from the corner positions p (3 x xyz) and normals n,
 * exactly as in Vlachos et al. 2001. */
void geo_pn_control_points(const float p[9], const float n[9], geo_pn_triangle *out);
/* b(u, v) with w = 1 - u - v: b300 at w = 1, b030 at u = 1, b003 at v = 1;
 * normal (unit, quadratic field) may be NULL. */
void geo_pn_evaluate(const geo_pn_triangle *t, double u, double v, double position[3], double normal[3]);

/* The (level+1)(level+2)/2 points of one PN triangle, row j (v = j/level)
 * holding i = 0..level-j (u = i/level), rows consecutive, by forward
 * differencing; normals (unit, quadratic field) may be NULL. No allocation. */
void geo_pn_grid(const geo_pn_triangle *t, uint32_t level, float *positions, float *normals);

/* Replaces every triangle of `mesh` (triangles only; its normals, or
 * area-weighted ones when it has none) by a PN triangle tessellated at the
 * level. Faces that share an edge and agree on its end normals meet
 * without cracks. */
geo_status geo_pn_tessellate(const geo_mesh *mesh, const geo_pn_options *options, geo_mesh **out,
                             geo_pn_stats *stats);

#ifdef __cplusplus
}
#endif

#endif /* GEO_PN_H */
