/* The CGAL backend (libgeo/shim/cgal.cpp), behind a C API. libgeo's own
 * modules call it through their public functions (geo_orient3d_exact,
 * GEO_TRIANGULATE_CDT, the cgal CSG backend), so most programs never include
 * this header. It links in every build: without CGAL (GEO_WITH_CGAL=OFF or
 * libcgal-dev missing) the functions returning geo_status report
 * GEO_ERR_UNSUPPORTED, and the orientation tests return 0 with the same
 * message in geo_last_error(). */
#ifndef GEO_CGAL_H
#define GEO_CGAL_H

#include <stdint.h>

#include "geo/core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Exact orientation (Exact_predicates_inexact_constructions_kernel):
 * +1 when d is above the plane a, b, c (counter-clockwise seen from above,
 * i.e. on the side of (b - a) x (c - a)), -1 below, 0 coplanar. */
int geo_cgal_orient3d(const double a[3], const double b[3], const double c[3], const double d[3]);
/* +1 when c is left of a→b, -1 right, 0 collinear. */
int geo_cgal_orient2d(const double a[2], const double b[2], const double c[2]);

/* Constrained Delaunay triangulation of a polygon with holes: every ring
 * segment is a constraint, faces are kept by nesting depth (odd depth from
 * the unbounded face is inside), so holes and islands in holes work for any
 * winding. Constraints that cross create intersection points, appended after
 * the input points. Outputs come from `allocator` (NULL: malloc), sized
 * 3 * triangle_count uint32_t and 2 * point_count doubles; CGAL's own
 * working memory is the C++ heap's. Triangles are counter-clockwise and
 * index the output points, whose first entries are the input points.
 * Duplicate input points share one index (the first). */
geo_status geo_cgal_cdt(const double *xy, const uint32_t *ring_offsets, uint32_t ring_count,
                        const geo_allocator *allocator, uint32_t **triangles, uint32_t *triangle_count,
                        double **points, uint32_t *point_count);

/* Boolean operation on two closed, oriented triangle meshes by CGAL's
 * Polygon Mesh Processing corefinement. op: 0 union, 1 intersection,
 * 2 difference (a minus b). Inputs are xyz floats and triangle indices;
 * outputs are positions (xyz double, 3 * vertex_count) and triangle indices
 * (3 * triangle_count) from `allocator` (NULL: malloc). */
geo_status geo_cgal_boolean(int op, const float *a_positions, uint32_t a_vertex_count,
                            const uint32_t *a_triangles, uint32_t a_triangle_count,
                            const float *b_positions, uint32_t b_vertex_count,
                            const uint32_t *b_triangles, uint32_t b_triangle_count,
                            const geo_allocator *allocator, double **out_positions, uint32_t *out_vertex_count,
                            uint32_t **out_triangles, uint32_t *out_triangle_count);

#ifdef __cplusplus
}
#endif

#endif /* GEO_CGAL_H */
