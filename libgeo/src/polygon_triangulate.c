/* Triangulating a 2D polygon: the entry point that checks the polygon and
 * dispatches on the method (ear clipping, CGAL's constrained Delaunay, the
 * book's fan and vector method, §4.13), the method names, and the area
 * sums the stats and geo_polygon2d_deviation report. See geo/polygon.h. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/cgal.h"
#include "geo/polygon.h"
#include "internal/alloc.h"
#include "internal/enum_names.h"
#include "internal/error.h"
#include "internal/polygon.h"

static const char *const method_names[] = {[GEO_TRIANGULATE_EAR] = "ear", [GEO_TRIANGULATE_CDT] = "cdt",
                                           [GEO_TRIANGULATE_FAN] = "fan", [GEO_TRIANGULATE_VECTOR] = "vector"};

const char *geo_triangulate_method_name(geo_triangulate_method method)
{
    return geo_enum_name(method_names, GEO_COUNT_OF(method_names), (int)method);
}

geo_status geo_triangulate_method_from_name(const char *name, geo_triangulate_method *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(method_names, GEO_COUNT_OF(method_names), "method", name, &value);
    if (!s)
        *out = (geo_triangulate_method)value;
    return s;
}

geo_triangulate_options geo_triangulate_options_default(void)
{
    geo_triangulate_options o;
    memset(&o, 0, sizeof o);
    return o;
}

void geo_triangulation_free(geo_triangulation *t)
{
    if (!t)
        return;
    geo_free(t->allocator, t->triangles, t->triangles_bytes);
    geo_free(t->allocator, t->points, t->points_bytes);
    memset(t, 0, sizeof *t);
}

/* Areas are summed relative to the first point (smaller products, less
 * cancellation for map coordinates far from the origin) in long double with
 * Neumaier's compensation, so an exact tiling reports a deviation at the
 * level of the input's own rounding, not of the summation's. */
typedef struct area_sum {
    long double sum, c;
} area_sum;

static void area_add(area_sum *s, long double v)
{
    long double t = s->sum + v;
    if (fabsl(s->sum) >= fabsl(v))
        s->c += (s->sum - t) + v;
    else
        s->c += (v - t) + s->sum;
    s->sum = t;
}

static long double ring_area2(const double *xy, uint32_t start, uint32_t end, double ox, double oy)
{
    area_sum s = {0, 0};
    for (uint32_t i = start, j = end - 1; i < end; j = i++) {
        long double xj = (long double)xy[2 * j] - ox, yj = (long double)xy[2 * j + 1] - oy;
        long double xi = (long double)xy[2 * i] - ox, yi = (long double)xy[2 * i + 1] - oy;
        area_add(&s, xj * yi - xi * yj);
    }
    return s.sum + s.c;
}

double geo_polygon2d_area(const geo_polygon2d *poly)
{
    if (poly->ring_count == 0 || poly->ring_offsets[1] == 0)
        return 0;
    double ox = poly->xy[0], oy = poly->xy[1];
    area_sum s = {0, 0};
    area_add(&s, fabsl(ring_area2(poly->xy, poly->ring_offsets[0], poly->ring_offsets[1], ox, oy)));
    for (uint32_t r = 1; r < poly->ring_count; r++)
        if (poly->ring_offsets[r + 1] > poly->ring_offsets[r])
            area_add(&s, -fabsl(ring_area2(poly->xy, poly->ring_offsets[r], poly->ring_offsets[r + 1], ox, oy)));
    long double area = s.sum + s.c;
    /* holes larger than the outline (a collapsed outline) leave nothing to cover */
    return area > 0 ? (double)(area / 2) : 0;
}

static double triangles_area(const double *xy, const uint32_t *t, size_t count, double ox, double oy)
{
    area_sum s = {0, 0};
    for (size_t k = 0; k < count; k++) {
        const double *a = xy + 2 * t[3 * k], *b = xy + 2 * t[3 * k + 1], *c = xy + 2 * t[3 * k + 2];
        long double ax = (long double)a[0] - ox, ay = (long double)a[1] - oy;
        long double bx = (long double)b[0] - ox, by = (long double)b[1] - oy;
        long double cx = (long double)c[0] - ox, cy = (long double)c[1] - oy;
        area_add(&s, fabsl((bx - ax) * (cy - ay) - (by - ay) * (cx - ax)));
    }
    return (double)((s.sum + s.c) / 2);
}

double geo_polygon2d_deviation(const geo_polygon2d *poly, const geo_triangulation *t)
{
    double polygon_area = geo_polygon2d_area(poly);
    double ox = 0, oy = 0;
    if (poly->ring_count > 0 && poly->ring_offsets[1] > 0) {
        ox = poly->xy[0];
        oy = poly->xy[1];
    }
    double tri_area = triangles_area(t->points, t->triangles, t->triangle_count, ox, oy);
    if (polygon_area == 0 && tri_area == 0)
        return 0;
    return fabs((tri_area - polygon_area) / polygon_area);
}

static geo_status check_polygon(const geo_polygon2d *poly)
{
    if (!poly || !poly->ring_offsets || (poly->ring_count > 0 && !poly->xy))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "polygon: NULL arrays");
    if (poly->ring_offsets[0] != 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "polygon: ring_offsets[0] must be 0");
    for (uint32_t r = 0; r < poly->ring_count; r++)
        if (poly->ring_offsets[r + 1] < poly->ring_offsets[r])
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "polygon: ring %u has a negative size", r);
    uint32_t total = poly->ring_offsets[poly->ring_count];
    for (uint32_t i = 0; i < total; i++)
        if (!isfinite(poly->xy[2 * i]) || !isfinite(poly->xy[2 * i + 1]))
            return geo_fail(GEO_ERR_INVALID_DATA, "polygon: point %u has a non-finite coordinate", i);
    return GEO_OK;
}

/* Ear clipping within its work budget, else (and for the CDT method) CGAL's
 * constrained Delaunay triangulation, which has no quadratic worst case.
 * Without CGAL ear clipping runs to the end, however long that takes. */
static geo_status ear_or_cdt(const geo_polygon2d *poly, geo_triangulate_method method, const geo_allocator *a,
                             geo_triangulation *out, uint64_t *steiner, geo_triangulate_method *fallback)
{
    geo_status status;
    uint32_t total = poly->ring_offsets[poly->ring_count];
    if (method == GEO_TRIANGULATE_EAR) {
        uint64_t budget = 0;
#ifdef GEO_HAVE_CGAL
        budget = GEO_EARCUT_BUDGET(total);
#endif
        size_t count;
        bool exhausted;
        status = geo_earcut_triangulate(poly, a, budget, &out->triangles, &count, &out->triangles_bytes, &exhausted);
        if (status || !exhausted) {
            out->triangle_count = (uint32_t)count;
            return status;
        }
        out->triangles = NULL;
        out->triangles_bytes = 0;
        *fallback = GEO_TRIANGULATE_CDT;
    }
    /* without CGAL its stand-in says which build option brings it */
    status = geo_cgal_cdt(poly->xy, poly->ring_offsets, poly->ring_count, a, &out->triangles, &out->triangle_count,
                          &out->points, &out->point_count);
    out->triangles_bytes = (size_t)out->triangle_count * 3 * sizeof(uint32_t);
    out->points_bytes = (size_t)out->point_count * 2 * sizeof(double);
    if (status)
        return status;
    *steiner = out->point_count > total ? out->point_count - total : 0;
    return GEO_OK;
}

static double orient(const double *xy, uint32_t a, uint32_t b, uint32_t c)
{
    return (xy[2 * b] - xy[2 * a]) * (xy[2 * c + 1] - xy[2 * a + 1]) -
           (xy[2 * b + 1] - xy[2 * a + 1]) * (xy[2 * c] - xy[2 * a]);
}

static bool segments_touch(const double *xy, uint32_t p, uint32_t q, uint32_t r, uint32_t s)
{
    double o1 = orient(xy, p, q, r), o2 = orient(xy, p, q, s);
    double o3 = orient(xy, r, s, p), o4 = orient(xy, r, s, q);
    if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
        return true;
    /* a corner on the other segment */
    const double *P = xy + 2 * p, *Q = xy + 2 * q, *R = xy + 2 * r, *S = xy + 2 * s;
#define ON(o, A, B, C) ((o) == 0 && fmin(A[0], B[0]) <= C[0] && C[0] <= fmax(A[0], B[0]) && \
                        fmin(A[1], B[1]) <= C[1] && C[1] <= fmax(A[1], B[1]))
    bool on = ON(o1, P, Q, R) || ON(o2, P, Q, S) || ON(o3, R, S, P) || ON(o4, R, S, Q);
#undef ON
    return on;
}

/* Pairwise check that no two edges of the ring meet but at their shared
 * corner: quadratic, so only for rings the caller knows are small. */
static bool ring_is_simple(const double *xy, const uint32_t *ring, size_t m)
{
    for (size_t i = 0; i < m; i++)
        for (size_t j = i + 2; j < m; j++) {
            if (i == 0 && j == m - 1)
                continue;
            if (segments_touch(xy, ring[i], ring[i + 1], ring[j], ring[(j + 1) % m]))
                return false;
        }
    return true;
}

static int compare_u64(const void *pa, const void *pb)
{
    uint64_t x = *(const uint64_t *)pa, y = *(const uint64_t *)pb;
    return x < y ? -1 : x > y;
}

static bool has_key(const uint64_t *keys, size_t n, uint64_t key)
{
    return bsearch(&key, keys, n, sizeof *keys, compare_u64) != NULL;
}

/* Whether triangles tile the counter-clockwise ring ring[0..m) without a
 * crack, an overlap or a flipped or flat triangle: every triangle turns
 * left, no directed edge is used twice, and the edges without a twin are
 * exactly the ring's. 1 yes, 0 no, -1 out of memory. */
static int tiles_ring(const geo_allocator *a, const double *xy, const uint32_t *ring, size_t m,
                      const uint32_t *t, size_t count)
{
    for (size_t k = 0; k < count; k++) {
        const double *p = xy + 2 * t[3 * k], *q = xy + 2 * t[3 * k + 1], *r = xy + 2 * t[3 * k + 2];
        if ((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]) <= 0)
            return 0;
    }
    size_t ne = 3 * count, bytes = (ne + m) * sizeof(uint64_t);
    uint64_t *keys = geo_alloc(a, bytes ? bytes : 1);
    if (!keys)
        return -1;
    uint64_t *ring_keys = keys + ne;
    for (size_t k = 0; k < count; k++)
        for (int e = 0; e < 3; e++)
            keys[3 * k + e] = (uint64_t)t[3 * k + e] << 32 | t[3 * k + (e + 1) % 3];
    for (size_t i = 0; i < m; i++)
        ring_keys[i] = (uint64_t)ring[i] << 32 | ring[(i + 1) % m];
    qsort(keys, ne, sizeof *keys, compare_u64);
    qsort(ring_keys, m, sizeof *keys, compare_u64);
    int ok = 1;
    size_t unpaired = 0;
    for (size_t i = 0; i < ne && ok; i++) {
        if (i > 0 && keys[i] == keys[i - 1])
            ok = 0;
        uint64_t twin = keys[i] << 32 | keys[i] >> 32;
        if (!has_key(keys, ne, twin)) {
            unpaired++;
            if (!has_key(ring_keys, m, keys[i]))
                ok = 0;
        }
    }
    if (unpaired != m)
        ok = 0;
    geo_free(a, keys, bytes ? bytes : 1);
    return ok;
}

/* The triangulation proper, without the ring checks (see internal/polygon.h). */
/* What both entry points do first: the defaults for NULL options, an
 * empty result on the caller's allocator, and the checks of the polygon
 * itself and of its method. */
static geo_status begin_triangulation(const geo_polygon2d *poly, const geo_triangulate_options **options,
                                      geo_triangulate_options *defaults, geo_triangulation *out)
{
    if (!*options) {
        *defaults = geo_triangulate_options_default();
        *options = defaults;
    }
    memset(out, 0, sizeof *out);
    out->allocator = (*options)->allocator;
    geo_status status = check_polygon(poly);
    geo_triangulate_method method = (*options)->method;
    if (!status && poly->ring_count > 1 && (method == GEO_TRIANGULATE_FAN || method == GEO_TRIANGULATE_VECTOR))
        status = geo_fail(GEO_ERR_UNSUPPORTED, "the %s method takes no holes (use ear or cdt)",
                          geo_triangulate_method_name(method));
    return status;
}

geo_status geo_polygon2d_triangulate_unchecked(const geo_polygon2d *poly, const geo_triangulate_options *options,
                                               geo_triangulation *out, geo_triangulate_stats *stats)
{
    geo_triangulate_options defaults;
    geo_status status = begin_triangulation(poly, &options, &defaults, out);
    if (status)
        return status;
    const geo_allocator *a = options->allocator;
    double t0 = geo_cpu_seconds();
    uint32_t total = poly->ring_count ? poly->ring_offsets[poly->ring_count] : 0;
    uint64_t steiner = 0;
    /* the method that took over from one past its work budget, if any */
    geo_triangulate_method fallback = options->method;
    if (poly->ring_count == 0) {
        /* nothing to do */
    } else if (options->method == GEO_TRIANGULATE_EAR || options->method == GEO_TRIANGULATE_CDT) {
        status = ear_or_cdt(poly, options->method, a, out, &steiner, &fallback);
        if (status)
            return status;
    } else if (options->method == GEO_TRIANGULATE_FAN || options->method == GEO_TRIANGULATE_VECTOR) {
        uint32_t n = poly->ring_offsets[1];
        /* drop a closing duplicate and consecutive duplicates */
        const size_t ring_bytes = (size_t)n * sizeof(uint32_t);
        uint32_t *ring = geo_alloc(a, ring_bytes);
        if (!ring)
            return geo_fail_oom();
        uint32_t m = 0;
        for (uint32_t i = 0; i < n; i++) {
            if (m > 0 && poly->xy[2 * i] == poly->xy[2 * ring[m - 1]] &&
                poly->xy[2 * i + 1] == poly->xy[2 * ring[m - 1] + 1])
                continue;
            ring[m++] = i;
        }
        while (m > 1 && poly->xy[2 * ring[m - 1]] == poly->xy[2 * ring[0]] &&
               poly->xy[2 * ring[m - 1] + 1] == poly->xy[2 * ring[0] + 1])
            m--;
        /* counter-clockwise order */
        if (m >= 3) {
            double area = 0;
            for (uint32_t i = 0; i < m; i++) {
                uint32_t a = ring[i], b = ring[(i + 1) % m];
                area += poly->xy[2 * a] * poly->xy[2 * b + 1] - poly->xy[2 * b] * poly->xy[2 * a + 1];
            }
            if (area < 0)
                for (uint32_t i = 0; i < m / 2; i++) {
                    uint32_t tmp = ring[i];
                    ring[i] = ring[m - 1 - i];
                    ring[m - 1 - i] = tmp;
                }
        }
        point_list pts = {.allocator = a};
        pts.xy = geo_alloc(a, ((size_t)total + 16) * 2 * sizeof(double));
        if (!pts.xy) {
            geo_free(a, ring, ring_bytes);
            return geo_fail_oom();
        }
        pts.cap = (size_t)total + 16;
        memcpy(pts.xy, poly->xy, (size_t)total * 2 * sizeof(double));
        pts.n = total;
        index_list tris = {.allocator = a};
        bool redo_by_ear = false;
        if (m >= 3) {
            if (options->method == GEO_TRIANGULATE_FAN)
                status = geo_fan_triangulate(pts.xy, ring, m, &tris) ? GEO_OK : geo_fail_oom();
            else
            {
                bool exhausted = false;
                status = geo_vector_triangulate(&pts, ring, m, &tris, &steiner,
                                                GEO_VECTOR_BUDGET(m), &exhausted);
                if (!status && !exhausted) {
                    int ok = tiles_ring(a, pts.xy, ring, m, tris.v, tris.n / 3);
                    if (ok < 0)
                        status = geo_fail_oom();
                    exhausted = ok == 0;
                }
                /* a cut the rounding defeats (or a ring that is not simple)
                 * leaves no ray hit or no corner to cut to: ear clipping
                 * takes any ring; a ring that truly crosses itself (checked
                 * pairwise while that is cheap) stays an error the caller
                 * can count */
                if (status == GEO_ERR_INVALID_DATA && !(m <= 4096 && !ring_is_simple(pts.xy, ring, m))) {
                    status = GEO_OK;
                    exhausted = true;
                }
                if (!status && exhausted)
                    redo_by_ear = true;
            }
        }
        geo_free(a, ring, ring_bytes);
        if (redo_by_ear) {
            /* past the budget, or (on input that rounding defeats) a tiling
             * with a crack or a flipped triangle: ear clipping instead */
            geo_free(a, pts.xy, pts.cap * 2 * sizeof(double));
            geo_free(a, tris.v, tris.cap * sizeof(uint32_t));
            steiner = 0;
            fallback = GEO_TRIANGULATE_EAR;
            status = ear_or_cdt(poly, GEO_TRIANGULATE_EAR, a, out, &steiner, &fallback);
            if (status)
                return status;
            goto measured;
        }
        if (status) {
            geo_free(a, pts.xy, pts.cap * 2 * sizeof(double));
            geo_free(a, tris.v, tris.cap * sizeof(uint32_t));
            return status;
        }
        out->triangles = tris.v;
        out->triangles_bytes = tris.cap * sizeof(uint32_t);
        out->triangle_count = (uint32_t)(tris.n / 3);
        out->points = pts.xy;
        out->points_bytes = pts.cap * 2 * sizeof(double);
        out->point_count = (uint32_t)pts.n;
    } else {
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "unknown triangulation method %d", (int)options->method);
    }
measured:
    if (!out->points) {
        out->points_bytes = (size_t)total * 2 * sizeof(double);
        out->points = geo_alloc(a, out->points_bytes);
        if (!out->points) {
            geo_triangulation_free(out);
            return geo_fail_oom();
        }
        memcpy(out->points, poly->xy, (size_t)total * 2 * sizeof(double));
        out->point_count = total;
    }
    double t1 = geo_cpu_seconds();
    if (stats) {
        memset(stats, 0, sizeof *stats);
        stats->polygons = 1;
        stats->triangles = out->triangle_count;
        stats->steiner_points = steiner;
        stats->budget_fallbacks = fallback != options->method ? 1 : 0;
        stats->fallback_method = fallback;
        /* the same sums as geo_polygon2d_deviation, each taken once */
        double before = geo_polygon2d_area(poly);
        double after = triangles_area(out->points, out->triangles, out->triangle_count,
                                      total && poly->ring_offsets[1] ? poly->xy[0] : 0,
                                      total && poly->ring_offsets[1] ? poly->xy[1] : 0);
        stats->area_before = before;
        stats->area_after = after;
        stats->deviation = before == 0 && after == 0 ? 0 : fabs((after - before) / before);
        stats->degenerate = out->triangle_count == 0 ? 1 : 0;
        stats->seconds = t1 - t0;
    }
    return GEO_OK;
}

/* The polygon without the holes that remove nothing (outside the outline,
 * or inside another hole), and the map from its points to the input's. */
typedef struct kept_rings {
    geo_polygon2d poly;
    double *xy;
    uint32_t *offsets, *map;
    size_t xy_bytes, offsets_bytes, map_bytes;
} kept_rings;

static void kept_free(const geo_allocator *a, kept_rings *k)
{
    geo_free(a, k->xy, k->xy_bytes);
    geo_free(a, k->offsets, k->offsets_bytes);
    geo_free(a, k->map, k->map_bytes);
}

static geo_status keep_rings(const geo_polygon2d *poly, const geo_ring_index *ix, const geo_allocator *a,
                             kept_rings *k)
{
    memset(k, 0, sizeof *k);
    uint32_t total = poly->ring_offsets[poly->ring_count];
    k->xy_bytes = (size_t)total * 2 * sizeof(double);
    k->offsets_bytes = ((size_t)poly->ring_count + 1) * sizeof(uint32_t);
    k->map_bytes = (size_t)total * sizeof(uint32_t);
    k->xy = geo_alloc(a, k->xy_bytes);
    k->offsets = geo_alloc(a, k->offsets_bytes);
    k->map = geo_alloc(a, k->map_bytes);
    if (!k->xy || !k->offsets || !k->map) {
        kept_free(a, k);
        return geo_fail_oom();
    }
    uint32_t rings = 0, n = 0;
    k->offsets[0] = 0;
    for (uint32_t r = 0; r < poly->ring_count; r++) {
        if (r > 0 && (ix->rings[r].outside || ix->rings[r].inside_hole))
            continue;
        for (uint32_t i = poly->ring_offsets[r]; i < poly->ring_offsets[r + 1]; i++) {
            k->xy[2 * n] = poly->xy[2 * i];
            k->xy[2 * n + 1] = poly->xy[2 * i + 1];
            k->map[n++] = i;
        }
        k->offsets[++rings] = n;
    }
    k->poly = (geo_polygon2d){k->xy, k->offsets, rings};
    return GEO_OK;
}

/* Moves a triangulation of the kept rings onto the input's numbering
 * (points the method added follow the input points), keeping only the
 * triangles with keep[f] set (all when keep is NULL). */
static geo_status renumber(const geo_polygon2d *poly, const kept_rings *k, const uint8_t *keep,
                           const geo_allocator *a, geo_triangulation *t, geo_triangulation *out)
{
    uint32_t total = poly->ring_offsets[poly->ring_count], kept = k->poly.ring_offsets[k->poly.ring_count];
    uint32_t extra = t->point_count > kept ? t->point_count - kept : 0;
    memset(out, 0, sizeof *out);
    out->allocator = a;
    out->point_count = total + extra;
    out->points_bytes = (size_t)out->point_count * 2 * sizeof(double);
    out->triangles_bytes = (size_t)t->triangle_count * 3 * sizeof(uint32_t);
    out->points = geo_alloc(a, out->points_bytes);
    out->triangles = geo_alloc(a, out->triangles_bytes);
    if (!out->points || !out->triangles) {
        geo_triangulation_free(out);
        return geo_fail_oom();
    }
    memcpy(out->points, poly->xy, (size_t)total * 2 * sizeof(double));
    if (extra)
        memcpy(out->points + 2 * (size_t)total, t->points + 2 * (size_t)kept, (size_t)extra * 2 * sizeof(double));
    uint32_t n = 0;
    for (uint32_t f = 0; f < t->triangle_count; f++) {
        const uint32_t *v = t->triangles + 3 * (size_t)f;
        if (keep && !keep[f])
            continue;
        for (int e = 0; e < 3; e++)
            out->triangles[3 * (size_t)n + e] = v[e] < kept ? k->map[v[e]] : v[e] - kept + total;
        n++;
    }
    out->triangle_count = n;
    return GEO_OK;
}

/* Which triangles of t to keep on a polygon whose rings cross: those in
 * the domain. With `whole`, each triangle is tested whole (ear clipping's
 * may reach across a ring; *straddling counts those),
 * else by its centroid (CDT's, which has a point at every crossing, are on
 * one side of every ring). */
static uint8_t *choose_triangles(geo_ring_index *ix, const geo_triangulation *t, bool whole, const geo_allocator *a,
                                 size_t *bytes, uint32_t *straddling)
{
    *bytes = (size_t)t->triangle_count;
    *straddling = 0;
    uint8_t *keep = geo_alloc(a, *bytes);
    if (!keep)
        return NULL;
    for (uint32_t f = 0; f < t->triangle_count; f++) {
        const uint32_t *v = t->triangles + 3 * (size_t)f;
        const double *p = t->points + 2 * (size_t)v[0], *q = t->points + 2 * (size_t)v[1],
                     *r = t->points + 2 * (size_t)v[2];
        if (whole) {
            /* a triangle across a ring stays when its centroid is inside:
             * dropping it would leave a hole where nothing takes over */
            int place = geo_ring_index_triangle_place(ix, p, q, r);
            keep[f] = place != 0;
            *straddling += place < 0;
        } else {
            double c[2] = {(p[0] + q[0] + r[0]) / 3, (p[1] + q[1] + r[1]) / 3};
            keep[f] = geo_ring_index_in_domain(ix, c);
        }
    }
    return keep;
}

geo_status geo_polygon2d_triangulate(const geo_polygon2d *poly, const geo_triangulate_options *options,
                                     geo_triangulation *out, geo_triangulate_stats *stats)
{
    geo_triangulate_options defaults;
    geo_status status = begin_triangulation(poly, &options, &defaults, out);
    if (status)
        return status;
    const geo_allocator *a = options->allocator;
    double t0 = geo_cpu_seconds();
    geo_ring_index ix;
    if (poly->ring_count == 0)
        return geo_polygon2d_triangulate_unchecked(poly, options, out, stats);
    uint32_t problems = 0;
    if ((status = geo_ring_index_build(poly, a, &ix)))
        return status;
    if ((status = geo_ring_index_check(&ix, &problems))) {
        geo_ring_index_free(&ix);
        return status;
    }
    if (problems == 0) {
        geo_ring_index_free(&ix);
        double checked = geo_cpu_seconds() - t0;
        status = geo_polygon2d_triangulate_unchecked(poly, options, out, stats);
        if (!status && stats)
            stats->seconds += checked;
        return status;
    }
    if (options->strict) {
        char first[1][GEO_TRIANGULATE_WARNING_SIZE];
        uint32_t n = geo_ring_index_messages(&ix, first, 1);
        geo_ring_index_free(&ix);
        return geo_fail(GEO_ERR_INVALID_DATA, "%s%s", first[0], n > 1 ? " (and more problems)" : "");
    }
    bool empty = false;
    for (uint32_t r = 1; r < poly->ring_count; r++)
        empty |= ix.rings[r].contains_outline;
    kept_rings k;
    if ((status = keep_rings(poly, &ix, a, &k))) {
        geo_ring_index_free(&ix);
        return status;
    }
    /* Crossing rings: CDT where CGAL is built in, which puts a point at
     * every crossing and keeps the faces inside an odd number of rings;
     * with holes, trimmed to the outline minus the holes (a point inside
     * two holes, or inside a hole outside the outline, is out). Without
     * CGAL, ear clipping (also for the fan and the vector method, which
     * need a simple ring), its triangles kept where their centroid is in
     * the domain, those reaching across a ring counted in a warning. */
    geo_triangulate_options o = *options;
    o.strict = false;
#ifdef GEO_HAVE_CGAL
    if (ix.any_crossing)
        o.method = GEO_TRIANGULATE_CDT;
#else
    if (ix.any_crossing)
        o.method = GEO_TRIANGULATE_EAR;
#endif
    geo_triangulation t;
    uint8_t *keep = NULL;
    size_t keep_bytes = 0;
    uint32_t straddling = 0;
    status = geo_polygon2d_triangulate_unchecked(&k.poly, &o, &t, stats);
    if (!status && empty)
        t.triangle_count = 0;
    if (!status && ix.any_crossing && (o.method != GEO_TRIANGULATE_CDT || k.poly.ring_count > 1)) {
        keep = choose_triangles(&ix, &t, o.method != GEO_TRIANGULATE_CDT, a, &keep_bytes, &straddling);
        if (!keep)
            status = geo_fail_oom();
    }
    if (!status) {
        status = renumber(poly, &k, keep, a, &t, out);
        geo_triangulation_free(&t);
    }
    if (!status && stats) {
        if (o.method != options->method) {
            stats->crossing_fallbacks = 1;
            stats->fallback_method = o.method;
        }
        if (empty)
            stats->area_before = 0;
        uint32_t total = poly->ring_offsets[poly->ring_count];
        stats->triangles = out->triangle_count;
        stats->steiner_points = out->point_count - total;
        stats->area_after = triangles_area(out->points, out->triangles, out->triangle_count,
                                           total && poly->ring_offsets[1] ? poly->xy[0] : 0,
                                           total && poly->ring_offsets[1] ? poly->xy[1] : 0);
        double before = stats->area_before, after = stats->area_after;
        stats->deviation = before == 0 && after == 0 ? 0 : fabs((after - before) / before);
        stats->degenerate = out->triangle_count == 0 ? 1 : 0;
        uint32_t n = geo_ring_index_messages(&ix, stats->warnings, GEO_TRIANGULATE_MAX_WARNINGS);
        if (straddling) {
            if (n < GEO_TRIANGULATE_MAX_WARNINGS)
                snprintf(stats->warnings[n], GEO_TRIANGULATE_WARNING_SIZE,
                         "%u ear-clipped triangles reach across a crossing ring (kept where their centroid "
                         "is inside; CDT, in a build with CGAL, would split them)", straddling);
            n++;
        }
        stats->warning_count = n;
        stats->seconds = geo_cpu_seconds() - t0;
    }
    geo_free(a, keep, keep_bytes);
    kept_free(a, &k);
    geo_ring_index_free(&ix);
    return status;
}
