/* Stands in for shim/cgal.cpp in builds without CGAL (GEO_WITH_CGAL=OFF or
 * libcgal-dev missing), so that geo/cgal.h links in every build: each
 * function reports GEO_ERR_UNSUPPORTED naming the option that brings it. */
#include <stddef.h>

#include "geo/cgal.h"
#include "internal/error.h"

#define GEO_CGAL_NEEDED "needs a build with GEO_WITH_CGAL=ON (libcgal-dev)"

/* No sign is right without the exact kernel: 0 with the reason recorded. */
int geo_cgal_orient3d(const double a[3], const double b[3], const double c[3], const double d[3])
{
    (void)a, (void)b, (void)c, (void)d;
    geo_fail(GEO_ERR_UNSUPPORTED, "exact predicates with CGAL " GEO_CGAL_NEEDED);
    return 0;
}

int geo_cgal_orient2d(const double a[2], const double b[2], const double c[2])
{
    (void)a, (void)b, (void)c;
    geo_fail(GEO_ERR_UNSUPPORTED, "exact predicates with CGAL " GEO_CGAL_NEEDED);
    return 0;
}

geo_status geo_cgal_cdt(const double *xy, const uint32_t *ring_offsets, uint32_t ring_count,
                        const geo_allocator *allocator, uint32_t **triangles, uint32_t *triangle_count,
                        double **points, uint32_t *point_count)
{
    (void)xy, (void)ring_offsets, (void)ring_count, (void)allocator;
    *triangles = NULL;
    *points = NULL;
    *triangle_count = *point_count = 0;
    return geo_fail(GEO_ERR_UNSUPPORTED, "constrained Delaunay triangulation with CGAL " GEO_CGAL_NEEDED);
}

geo_status geo_cgal_boolean(int op, const float *a_positions, uint32_t a_vertex_count,
                            const uint32_t *a_triangles, uint32_t a_triangle_count,
                            const float *b_positions, uint32_t b_vertex_count,
                            const uint32_t *b_triangles, uint32_t b_triangle_count,
                            const geo_allocator *allocator, double **out_positions, uint32_t *out_vertex_count,
                            uint32_t **out_triangles, uint32_t *out_triangle_count)
{
    (void)op, (void)a_positions, (void)a_vertex_count, (void)a_triangles, (void)a_triangle_count, (void)allocator;
    (void)b_positions, (void)b_vertex_count, (void)b_triangles, (void)b_triangle_count;
    *out_positions = NULL;
    *out_triangles = NULL;
    *out_vertex_count = *out_triangle_count = 0;
    return geo_fail(GEO_ERR_UNSUPPORTED, "CSG with CGAL " GEO_CGAL_NEEDED);
}
