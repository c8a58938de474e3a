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
#include "internal/alloc.h"

/* ---- growable lists ------------------------------------------------------ */

typedef struct index_list {
    uint32_t *v;
    size_t n, cap;
    const geo_allocator *allocator; /* NULL: the C library */
} index_list;

static inline bool list_push(index_list *l, uint32_t x)
{
    if (l->n == l->cap) {
        size_t cap = l->cap ? l->cap * 2 : 16;
        uint32_t *v = geo_realloc(l->allocator, l->v, l->cap * sizeof *v, cap * sizeof *v);
        if (!v)
            return false;
        l->v = v;
        l->cap = cap;
    }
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
    if (l->n == l->cap) {
        size_t cap = l->cap ? l->cap * 2 : 64;
        double *v = geo_realloc(l->allocator, l->xy, l->cap * 2 * sizeof *v, cap * 2 * sizeof *v);
        if (!v)
            return false;
        l->xy = v;
        l->cap = cap;
    }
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

#endif
