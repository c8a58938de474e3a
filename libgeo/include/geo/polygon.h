/* Polygons: planes, side tests, intersections, splitting and triangulation
 * (book §4.7–4.11, §4.13).
 *
 * Geometry here is in double precision: mesh positions are float, but the
 * predicates that decide topology (which side, is this an ear) need the
 * extra bits, and the cost is negligible next to the memory traffic.
 */
#ifndef GEO_POLYGON_H
#define GEO_POLYGON_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- planes and side tests (§4.7, §4.8) -------------------------------- */

/* The plane n·p + d = 0 (§4.7: D = -n·a for any point a in the plane).
 * n is unit length for planes made by the functions below. */
typedef struct geo_plane {
    double n[3];
    double d;
} geo_plane;

typedef enum geo_side {
    GEO_SIDE_ON = 0,    /* within the tolerance of the plane */
    GEO_SIDE_FRONT = 1, /* n·p + d > 0: the side the normal points to */
    GEO_SIDE_BACK = 2,
    GEO_SIDE_SPANNING = 3 /* polygons only: corners on both sides */
} geo_side;

/* Plane of a polygon given by `count` points (xyz floats, element i at
 * positions + 3 * index[i], or at positions + 3 * i when index is NULL), by
 * Newell's method: the normal is the sum of the edge cross products, which
 * is exact for planar polygons and a least-squares-like fit for slightly
 * non-planar ones, and never picks three unlucky collinear corners. The
 * plane passes through the centroid of the corners. Returns
 * GEO_ERR_INVALID_DATA when the polygon has no area (collinear or < 3
 * points); *out is then the zero plane. */
geo_status geo_plane_from_polygon(const float *positions, const uint32_t *index, uint32_t count,
                                  geo_plane *out);
/* Plane through three points (counter-clockwise seen from the front). */
geo_status geo_plane_from_points(const double a[3], const double b[3], const double c[3], geo_plane *out);

/* Signed distance of p from a unit-normal plane (§4.7: n·p + D). */
static inline double geo_plane_distance(const geo_plane *plane, const double p[3])
{
    return plane->n[0] * p[0] + plane->n[1] * p[1] + plane->n[2] * p[2] + plane->d;
}

/* Tolerance policy: a point is ON the plane when |n·p + d| <= epsilon, and
 * epsilon is relative to the size of the data: geo_plane_tolerance(extent)
 * = extent * GEO_PLANE_RELATIVE_EPSILON, where extent is the bounding box
 * diagonal of the mesh (or polygon) being processed. Absolute thresholds
 * are wrong for both a 1 mm part and a 10 km terrain; 1e-5 of the extent
 * is well above float rounding of positions (~6e-8 relative) and well below
 * any feature a model means to have. */
#define GEO_PLANE_RELATIVE_EPSILON 1e-5
static inline double geo_plane_tolerance(double extent)
{
    return extent > 0.0 ? extent * GEO_PLANE_RELATIVE_EPSILON : 1e-12;
}

/* Which side of the plane p is on, with the tolerance above (§4.7). */
geo_side geo_plane_classify_point(const geo_plane *plane, const double p[3], double epsilon);

/* Exact orientation of d against the plane through a, b, c (counter-
 * clockwise seen from the front): FRONT, BACK or ON with no tolerance and
 * no rounding error, through CGAL's exact predicates. GEO_ERR_UNSUPPORTED
 * in builds without CGAL. */
geo_status geo_orient3d_exact(const double a[3], const double b[3], const double c[3], const double d[3],
                              geo_side *out);
/* Same in 2D: FRONT = c left of a→b (counter-clockwise), BACK = right. */
geo_status geo_orient2d_exact(const double a[2], const double b[2], const double c[2], geo_side *out);

/* Intersection of segment a→b with the plane (§4.8): true when the segment
 * crosses it, with mu in [0, 1] (point = a + mu (b - a)) and the point in
 * `point` (may be NULL). A segment lying in the plane gives false. */
bool geo_segment_plane_intersect(const double a[3], const double b[3], const geo_plane *plane, double *mu,
                                 double point[3]);

/* Ray–triangle intersection (§4.10), barycentric: the ray origin + t dir
 * hits triangle a, b, c when t >= 0 and the barycentric coordinates
 * (1 - u - v, u, v) are all >= 0 (edges count as hits). Either winding. */
bool geo_ray_triangle_intersect(const double origin[3], const double dir[3], const double a[3],
                                const double b[3], const double c[3], double *t, double *u, double *v);

/* Line–sphere intersection (§4.11): points origin + mu dir for any dir
 * (need not be unit). Returns the number of intersections (0, 1 or 2),
 * mu[0] <= mu[1]. */
int geo_line_sphere_intersect(const double origin[3], const double dir[3], const double center[3],
                              double radius, double mu[2]);

/* ---- splitting a polygon (§4.9) ---------------------------------------- */

/* A polygon corner with all the attributes a mesh vertex may carry. */
typedef struct geo_poly_vertex {
    double position[3];
    float normal[3];
    float uv[2];
    float color[4];
} geo_poly_vertex;

typedef enum geo_split_result {
    GEO_SPLIT_FRONT = 0,          /* whole polygon in front: copied to front */
    GEO_SPLIT_BACK = 1,           /* whole polygon behind: copied to back */
    GEO_SPLIT_COPLANAR_FRONT = 2, /* in the plane, facing the same way: copied to front */
    GEO_SPLIT_COPLANAR_BACK = 3,  /* in the plane, facing the other way: copied to back */
    GEO_SPLIT_SPANNING = 4        /* split into a front and a back part */
} geo_split_result;

/* Splits a (convex or not) polygon by a plane, walking its segments as the
 * book does (§4.9): corners go to the side they are on, and every segment
 * that crosses the plane contributes its intersection to both outputs, with
 * all attributes interpolated there (normals re-normalised). A polygon whose
 * corners are all within epsilon of the plane is coplanar. Otherwise a
 * corner counts as on the plane (and goes to both sides, so no sliver is
 * created next to it) when it is within epsilon of the intersection line
 * measured in the polygon's own plane, i.e. within epsilon * sin(angle
 * between the planes) of the plane: a plane grazing a small polygon must not
 * lump far-apart corners together, which would make the parts overlap.
 * Consecutive duplicates are not emitted; outputs with fewer than three
 * corners are returned empty (*front_count / *back_count = 0).
 * `front` and `back` each need room for 2 * count corners. `polygon_normal`
 * decides the coplanar case (may be NULL: computed by Newell's method). */
geo_split_result geo_polygon_split(const geo_poly_vertex *polygon, uint32_t count, const geo_plane *plane,
                                   double epsilon, const double *polygon_normal, geo_poly_vertex *front,
                                   uint32_t *front_count, geo_poly_vertex *back, uint32_t *back_count);

/* ---- triangulation (§4.13) --------------------------------------------- */

typedef enum geo_triangulate_method {
    GEO_TRIANGULATE_EAR = 0, /* ear clipping with hole bridging and z-order hashing (default) */
    GEO_TRIANGULATE_CDT = 1, /* constrained Delaunay through CGAL (maximises the minimum angle) */
    GEO_TRIANGULATE_FAN = 2, /* the book's convex fan v1, v(i+1), v(i+2) */
    GEO_TRIANGULATE_VECTOR = 3 /* the book's vector method: split at concave corners, then fan */
} geo_triangulate_method;

/* "ear", "cdt", "fan", "vector"; from_name returns GEO_ERR_INVALID_ARGUMENT
 * for any other name (*out unchanged; the message lists the valid names). */
const char *geo_triangulate_method_name(geo_triangulate_method method);
geo_status geo_triangulate_method_from_name(const char *name, geo_triangulate_method *out);

typedef struct geo_triangulate_options {
    geo_triangulate_method method; /* 0: ear clipping */
    /* 2D polygons: rings that cross, holes outside the outline or inside
     * another hole are an error (GEO_ERR_INVALID_DATA with the first
     * problem) instead of warnings in the stats. */
    bool strict;
    /* For a 2D triangulation's result and scratch (NULL: the C library);
     * geo_mesh_triangulate uses the mesh's own allocator. */
    const geo_allocator *allocator;
} geo_triangulate_options;
geo_triangulate_options geo_triangulate_options_default(void);

/* Area of mesh faces. A planar face has one area, and every triangulation
 * of it must keep it. A non-planar face has none: the two diagonals of a
 * bent quad give two surfaces of different area, and neither is "the"
 * face. What stays well defined is the face's vector area (half its Newell
 * sum), whose length is the area of the face projected on its best plane:
 * the same for planar faces, independent of the diagonals otherwise, and
 * a lower bound for any surface spanning the face. So for meshes
 * area_before sums the faces' vector areas, area_after sums each triangle's
 * area projected on its face's best plane (exactly its area for planar
 * faces), and `deviation` measures the triangulation itself: it is 0 up
 * to rounding for every method that covers each face once, planar or not.
 * What bending does to the surface is reported apart: surface_area_after
 * (the triangles' areas in space) and, for the non-planar faces alone,
 * nonplanar_area (their vector areas) against nonplanar_surface_area (the
 * area of their triangles in space), which depends on the diagonals the
 * method chose. */
#define GEO_TRIANGULATE_MAX_WARNINGS 8
#define GEO_TRIANGULATE_WARNING_SIZE 160
typedef struct geo_triangulate_stats {
    uint64_t polygons;      /* polygons (faces of more than 3 corners, or rings sets) triangulated */
    uint64_t triangles;     /* triangles produced */
    uint64_t degenerate;    /* polygons dropped because they have no area */
    uint64_t nonplanar;     /* mesh faces further than the tolerance from their Newell plane */
    uint64_t steiner_points; /* points added (vector method split points, CDT intersections) */
    uint64_t fallbacks;     /* mesh faces the vector method cannot take (not simple): ear-clipped */
    double area_before;     /* polygon area: |outline| - sum |holes|; for meshes, the faces' areas as above */
    double area_after;      /* sum of |triangle areas| (for meshes measured on each face's plane) */
    double deviation;       /* |area_after - area_before| / area_before (0 when both are 0) */
    double seconds;         /* CPU time of the triangulation */
    /* meshes only (0 for 2D polygons): */
    double surface_area_after;     /* sum of the triangles' areas in space */
    double nonplanar_area;         /* vector area of the non-planar faces */
    double nonplanar_surface_area; /* area in space of their triangles (>= nonplanar_area) */
    /* Polygons that ran past their method's work budget (ear clipping on a
     * spiral or comb, whose ears are only at the tips, or the vector method's
     * repeated splits) and were triangulated by fallback_method instead: CDT
     * when built with CGAL, or ear clipping for the vector method. */
    uint64_t budget_fallbacks;
    geo_triangulate_method fallback_method; /* the method asked for when budget_fallbacks is 0 */
    /* 2D polygons whose rings cross (the outline or a hole crosses itself
     * or another ring): triangulated by fallback_method (CDT with CGAL,
     * else ear clipping) and trimmed to the triangles inside the outline
     * and outside every hole. */
    uint64_t crossing_fallbacks;
    /* Problems found in a 2D polygon's rings (see geo_polygon2d_triangulate),
     * each a message such as "ring 2 (hole 1) lies outside the outline";
     * the first GEO_TRIANGULATE_MAX_WARNINGS are kept. */
    uint32_t warning_count;
    char warnings[GEO_TRIANGULATE_MAX_WARNINGS][GEO_TRIANGULATE_WARNING_SIZE];
} geo_triangulate_stats;

/* A planar polygon with holes: ring r has the points
 * xy[2 * ring_offsets[r] .. 2 * ring_offsets[r + 1]). Ring 0 is the outline,
 * the others are holes. Rings may be open or closed (last point == first)
 * and of any winding. */
typedef struct geo_polygon2d {
    const double *xy;
    const uint32_t *ring_offsets; /* ring_count + 1 entries, ring_offsets[0] == 0 */
    uint32_t ring_count;
} geo_polygon2d;

/* Result of a 2D triangulation: triangles index `points`, whose first
 * entries are the input points (same indices), followed by any points the
 * method added. Free with geo_triangulation_free. */
typedef struct geo_triangulation {
    uint32_t triangle_count;
    uint32_t *triangles; /* 3 * triangle_count, counter-clockwise */
    uint32_t point_count;
    double *points; /* 2 * point_count */
    const geo_allocator *allocator; /* the options' allocator, which geo_triangulation_free uses */
    size_t triangles_bytes, points_bytes; /* private: the sizes allocated */
} geo_triangulation;
void geo_triangulation_free(geo_triangulation *t);

/* Triangulates a polygon with holes. Ear clipping follows the published
 * earcut algorithm (Mapbox, ISC): the outline and holes become one ring by
 * Eberly's bridges from each hole's leftmost point, ears are clipped with a
 * z-order curve index to find points inside candidate ears, and when no ear
 * is left it filters collinear/duplicate points, cures small local self-
 * intersections and finally splits the remainder along a valid diagonal.
 * Fan and vector accept no holes (GEO_ERR_UNSUPPORTED). Coordinates must be
 * finite (GEO_ERR_INVALID_DATA naming the point otherwise).
 *
 * The rings are checked first, in near-linear time (a grid over the
 * segments, exact orientation tests): a ring crossing itself, two rings
 * crossing, a hole outside the outline, a hole inside another hole, a hole
 * around the outline. Touching is allowed (a shared corner, a corner on an
 * edge, shared edges). Each problem is a warning in the stats (or, with
 * options->strict, the error). The result never covers the outside of the
 * outline nor the inside of a hole: holes that remove nothing (outside, or
 * inside another hole) are left out, a hole around the outline leaves no
 * triangles, and crossing rings are triangulated as described for
 * crossing_fallbacks; area_before is then the area of the polygon without
 * the holes left out. */
geo_status geo_polygon2d_triangulate(const geo_polygon2d *polygon, const geo_triangulate_options *options,
                                     geo_triangulation *out, geo_triangulate_stats *stats);

/* Polygon area |outline| - sum |holes| (shoelace), clamped at 0: holes that
 * outweigh the outline (a collapsed outline) leave nothing to cover. */
double geo_polygon2d_area(const geo_polygon2d *polygon);
/* The earcut deviation of a triangulation of `polygon`:
 * |sum |triangle area| - polygon area| / polygon area, 0 when both are 0. */
double geo_polygon2d_deviation(const geo_polygon2d *polygon, const geo_triangulation *t);

/* Reads a polygon with holes from JSON text: an array of rings, each an
 * array of [x, y] (extra coordinates ignored) — the earcut fixture format.
 * Allocates *xy and *ring_offsets (free with free()). `name` is used in
 * messages ("name:line:column: ..."). Coordinates must be finite and at
 * most FLT_MAX in size (triangulations become float meshes); others are
 * GEO_ERR_INVALID_DATA at their line and column. */
geo_status geo_polygon2d_parse_json(const char *text, size_t size, const char *name, double **xy,
                                    uint32_t **ring_offsets, uint32_t *ring_count);

/* Triangulates every face of more than three corners in place (faces keep
 * their order; a face becomes consecutive triangles; groups' face ranges and
 * per-face materials follow). Faces are projected on the dominant plane of
 * their Newell normal; faces without area are dropped and counted; non-
 * planar faces are counted and triangulated anyway on their best plane
 * (see geo_triangulate_stats for what area means for them). */
geo_status geo_mesh_triangulate(geo_mesh *mesh, const geo_triangulate_options *options,
                                geo_triangulate_stats *stats);

#ifdef __cplusplus
}
#endif

#endif /* GEO_POLYGON_H */
