/* What the polygon modules share and nobody else sees: the growable lists
 * the triangulations build their output in, and the methods behind
 * geo_polygon2d_triangulate (polygon_triangulate.c). The public entry points
 * are in geo/polygon.h. */
#ifndef GEO_INTERNAL_POLYGON_H
#define GEO_INTERNAL_POLYGON_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "geo/polygon.h"
#include "internal/growable.h"

/* ---- growable lists ------------------------------------------------------ */

typedef struct index_list {
    uint32_t *v;
    size_t n, cap;
    const geo_allocator *allocator; /* NULL: the C library */
} index_list;

static inline bool list_push(index_list *l, uint32_t x)
{
    if (!geo_grow(l->allocator, (void **)&l->v, &l->cap, l->n + 1, sizeof *l->v, 16))
        return false;
    l->v[l->n++] = x;
    return true;
}

typedef struct point_list {
    double *xy;
    size_t n, cap;
    const geo_allocator *allocator; /* NULL: the C library */
} point_list;

static inline bool points_push(point_list *l, double x, double y, uint32_t *index)
{
    if (!geo_grow(l->allocator, (void **)&l->xy, &l->cap, l->n + 1, 2 * sizeof *l->xy, 64))
        return false;
    l->xy[2 * l->n] = x;
    l->xy[2 * l->n + 1] = y;
    *index = (uint32_t)l->n++;
    return true;
}

/* ---- ear clipping (polygon_earcut.c) ------------------------------------- */

/* Triangles as earcut emits them: counter-clockwise with y up, 3 indices
 * into poly's points each; *tris (*tri_bytes long) is the allocator's.
 * With a nonzero budget, a polygon that needs more than that many ear
 * tests gives GEO_OK with *exhausted set and no triangles, so the caller
 * can take a method without the quadratic worst case. */
geo_status geo_earcut_triangulate(const geo_polygon2d *poly, const geo_allocator *allocator, uint64_t budget,
                                  uint32_t **tris, size_t *tri_count, size_t *tri_bytes, bool *exhausted);

/* The ear-test budget geo_polygon2d_triangulate gives ear clipping before
 * it falls back to CDT: ordinary polygons use a few tests per corner. */
#define GEO_EARCUT_BUDGET(points) (64 * (uint64_t)(points) + 100000)
/* Points looked at by the ear tests, per unit of that budget. */
#define GEO_EARCUT_SCAN_FACTOR 16

/* ---- the book's convex fan and vector method, §4.13 (polygon_vector.c) --- */

/* Fan from the first corner, dropping zero-area triangles (collinear
 * corners of a convex piece); false when out of memory. */
bool geo_fan_triangulate(const double *xy, const uint32_t *ring, size_t n, index_list *tris);

/* The vector method on the ring ring_in (n_in indices into pts, without
 * repeated consecutive corners): cuts run along diagonals between corners,
 * so no point is added (pts and *steiner are kept for the interface); a
 * ring it cannot cut (one that is not simple) is GEO_ERR_INVALID_DATA.
 * With a nonzero budget, a ring whose pieces together have more corners
 * than that gives GEO_OK with *exhausted set (tris then partial). */
geo_status geo_vector_triangulate(point_list *pts, const uint32_t *ring_in, size_t n_in, index_list *tris,
                                  uint64_t *steiner, uint64_t budget, bool *exhausted);

/* The vector method's budget: a few passes per corner suffice unless the
 * cuts peel one tooth at a time off a comb. */
#define GEO_VECTOR_BUDGET(points) (32 * (uint64_t)(points) + 100000)

/* geo_polygon2d_triangulate without the ring checks: mesh faces
 * (polygon_mesh.c) keep their own handling of faces that cross themselves
 * (ear clipping, counted), and a checked polygon is not checked twice. */
geo_status geo_polygon2d_triangulate_unchecked(const geo_polygon2d *poly, const geo_triangulate_options *options,
                                               geo_triangulation *out, geo_triangulate_stats *stats);

/* ---- ring checks (polygon_validate.c) ------------------------------------ */

/* Exact sign of (b - a) x (c - a): +1 when c is left of a->b. */
int geo_orient2d_sign(const double *a, const double *b, const double *c);

/* What the checks found about one ring (edges numbered from the ring's
 * first point: edge e runs from point e to point e + 1). */
typedef struct geo_ring_report {
    bool crosses_itself;   /* self_edge and self_other_edge (> self_edge) cross */
    bool crosses_ring;     /* its cross_edge crosses cross_other_edge of the earlier ring cross_ring */
    bool crossed;          /* a later ring crosses it */
    bool outside;          /* a hole that lies outside the outline */
    bool inside_hole;      /* a hole inside the hole hole_ring */
    bool contains_outline; /* a hole around the whole outline */
    uint32_t self_edge, self_other_edge, cross_ring, cross_edge, cross_other_edge, hole_ring;
} geo_ring_report;

/* The ring segments of a polygon in a uniform grid, for the crossing
 * checks and for point-in-domain queries. Borrows the polygon's arrays. */
typedef struct geo_ring_index {
    const double *xy;
    const uint32_t *ring_offsets;
    uint32_t ring_count;
    uint32_t seg_count;
    uint32_t *seg_start, *seg_end, *seg_ring; /* point indices and ring of each segment */
    double x0, y0, inv_w, inv_h;
    uint32_t nx, ny;
    uint32_t *cell_start, *cell_fill, *cell_seg; /* CSR: the segments of each cell */
    uint32_t *stamp, query;                     /* a segment's last query, so each counts once */
    uint32_t *touched;                          /* rings whose parity a query set */
    size_t touched_count;
    uint8_t *parity; /* per ring: the query point is inside it (even-odd) */
    geo_ring_report *rings;
    uint32_t problem_count;
    bool any_crossing; /* some ring crosses itself or another */
    const geo_allocator *allocator;
    size_t seg_bytes, cell_bytes, entry_bytes, ring_bytes, parity_bytes;
} geo_ring_index;

static inline const double *geo_ring_seg_a(const geo_ring_index *ix, uint32_t s)
{
    return ix->xy + 2 * (size_t)ix->seg_start[s];
}

static inline const double *geo_ring_seg_b(const geo_ring_index *ix, uint32_t s)
{
    return ix->xy + 2 * (size_t)ix->seg_end[s];
}

geo_status geo_ring_index_build(const geo_polygon2d *poly, const geo_allocator *a, geo_ring_index *ix);
void geo_ring_index_free(geo_ring_index *ix);
/* Finds crossings (polygon_crossings.c: a sweep, exact predicates; one
 * told per ring) and, for the rings that cross nothing, where each lies
 * (one corner against the other rings); *problem_count is the number of
 * problems, each one of the messages below. */
geo_status geo_ring_index_check(geo_ring_index *ix, uint32_t *problem_count);
/* The crossing part of geo_ring_index_check: sets the crossing fields of
 * ix->rings. */
geo_status geo_ring_index_find_crossings(geo_ring_index *ix);
/* Writes up to max messages ("ring 2 (hole 1) lies outside the outline");
 * returns how many problems there are. */
uint32_t geo_ring_index_messages(const geo_ring_index *ix, char (*messages)[GEO_TRIANGULATE_WARNING_SIZE],
                                 uint32_t max);
/* Whether pt is inside the outline and outside every hole (even-odd per
 * ring, so a crossing ring still has an inside). */
bool geo_ring_index_in_domain(geo_ring_index *ix, const double pt[2]);
/* Where a triangle lies: 1 wholly in the domain, 0 outside it (by its
 * centroid), -1 across a ring (a ring segment crosses an edge, or a ring
 * corner is inside it). */
int geo_ring_index_triangle_place(geo_ring_index *ix, const double *a, const double *b, const double *c);

#endif
