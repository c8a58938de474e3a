/* The book's triangulations of a simple polygon without holes (§4.13): the
 * fan of a convex polygon, and the vector method that cuts a concave one
 * into convex pieces first. */
#include <math.h>
#include <string.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/polygon.h"

static double tri_area2(const double *xy, uint32_t a, uint32_t b, uint32_t c)
{
    return (xy[2 * b] - xy[2 * a]) * (xy[2 * c + 1] - xy[2 * a + 1]) -
           (xy[2 * b + 1] - xy[2 * a + 1]) * (xy[2 * c] - xy[2 * a]);
}

/* Fan from the first corner, dropping zero-area triangles (collinear
 * corners of a convex piece). */
bool geo_fan_triangulate(const double *xy, const uint32_t *ring, size_t n, index_list *tris)
{
    for (size_t i = 1; i + 1 < n; i++) {
        if (tri_area2(xy, ring[0], ring[i], ring[i + 1]) == 0)
            continue;
        if (!list_push(tris, ring[0]) || !list_push(tris, ring[i]) || !list_push(tris, ring[i + 1]))
            return false;
    }
    return true;
}

/* The vector method: a corner whose cross product (v_i - v_{i-1}) x
 * (v_{i+1} - v_i) has the wrong sign is concave; extend the edge arriving
 * at it until it meets the boundary and split the polygon along that
 * segment, which leaves the corner convex in both pieces. Repeat on the
 * pieces until all are convex, then fan them. */
geo_status geo_vector_triangulate(point_list *pts, const uint32_t *ring_in, size_t n_in, index_list *tris,
                                  uint64_t *steiner, uint64_t budget, bool *exhausted)
{
    *exhausted = false;
    (void)steiner;
    uint64_t work = 0;
    geo_status status = GEO_OK;
    /* pieces as a stack of index rings */
    const geo_allocator *a = tris->allocator;
    index_list pending = {.allocator = a}; /* concatenated rings */
    index_list sizes = {.allocator = a};
    for (size_t i = 0; i < n_in; i++)
        if (!list_push(&pending, ring_in[i]))
            goto oom;
    if (!list_push(&sizes, (uint32_t)n_in))
        goto oom;
    size_t guard = 0, guard_max = 8 * n_in + 64;
    while (sizes.n > 0) {
        size_t n = sizes.v[--sizes.n];
        const size_t ring_bytes = n * sizeof(uint32_t);
        uint32_t *ring = geo_alloc(a, ring_bytes);
        if (!ring)
            goto oom;
        /* each piece costs a pass over its corners: a comb's teeth make that
         * quadratic, so past the budget the caller takes another method */
        work += n;
        if (budget && work > budget) {
            geo_free(a, ring, ring_bytes);
            *exhausted = true;
            goto done;
        }
        memcpy(ring, pending.v + pending.n - n, n * sizeof *ring);
        pending.n -= n;
        const double *xy = pts->xy;
        /* orientation of the piece */
        double area = 0;
        for (size_t i = 0; i < n; i++) {
            size_t j = (i + 1) % n;
            area += xy[2 * ring[i]] * xy[2 * ring[j] + 1] - xy[2 * ring[j]] * xy[2 * ring[i] + 1];
        }
        if (n < 3 || area == 0) {
            geo_free(a, ring, ring_bytes);
            continue;
        }
        double orient = area > 0 ? 1.0 : -1.0;
        size_t concave = n;
        for (size_t i = 0; i < n && concave == n; i++) {
            uint32_t a = ring[(i + n - 1) % n], b = ring[i], c = ring[(i + 1) % n];
            if (tri_area2(xy, a, b, c) * orient < 0)
                concave = i;
        }
        if (concave == n) {
            bool ok = geo_fan_triangulate(xy, ring, n, tris);
            geo_free(a, ring, ring_bytes);
            if (!ok)
                goto oom;
            continue;
        }
        if (++guard > guard_max) {
            geo_free(a, ring, ring_bytes);
            status = geo_fail(GEO_ERR_INVALID_DATA, "vector method: polygon is not simple");
            goto done;
        }
        uint32_t prev = ring[(concave + n - 1) % n], v = ring[concave];
        double ox = xy[2 * v], oy = xy[2 * v + 1];
        double dx = ox - xy[2 * prev], dy = oy - xy[2 * prev + 1];
        /* nearest boundary crossing of the ray v + t d, t > 0 */
        double best_t = INFINITY, best_s = 0;
        size_t best_edge = n;
        for (size_t e = 0; e < n; e++) {
            size_t e1 = (e + 1) % n;
            if (e == concave || e1 == concave)
                continue;
            double ax = xy[2 * ring[e]], ay = xy[2 * ring[e] + 1];
            double bx = xy[2 * ring[e1]], by = xy[2 * ring[e1] + 1];
            double ex = bx - ax, ey = by - ay;
            double den = dx * ey - dy * ex;
            if (den == 0)
                continue;
            double t = ((ax - ox) * ey - (ay - oy) * ex) / den;
            double s = ((ax - ox) * dy - (ay - oy) * dx) / den;
            if (t > 0 && s >= 0 && s <= 1 && t < best_t) {
                best_t = t;
                best_s = s;
                best_edge = e;
            }
        }
        if (best_edge == n) {
            geo_free(a, ring, ring_bytes);
            status = geo_fail(GEO_ERR_INVALID_DATA, "vector method: polygon is not simple");
            goto done;
        }
        /* Cut along a diagonal to a corner rather than to the hit point: a
         * point on the hit edge would be a T-junction whenever that edge is
         * a cut shared with another piece. The corner is found as in
         * Eberly's hole bridging: an end of the hit edge, unless corners lie
         * in the triangle (v, hit, end), then the one of those closest in
         * angle to the ray, which nothing can hide from v. */
        size_t e0 = best_edge, e1 = (best_edge + 1) % n;
        size_t prev_k = (concave + n - 1) % n, next_k = (concave + 1) % n;
        size_t w;
        if (best_s == 0 && e0 != prev_k && e0 != next_k) {
            w = e0;
        } else if (best_s == 1 && e1 != prev_k && e1 != next_k) {
            w = e1;
        } else {
            size_t m_k = e0 == next_k ? e1 : e1 == prev_k ? e0 : (best_s < 0.5 ? e0 : e1);
            double px = ox + best_t * dx, py = oy + best_t * dy;
            double mx = xy[2 * ring[m_k]], my = xy[2 * ring[m_k] + 1];
            double side = (px - ox) * (my - oy) - (py - oy) * (mx - ox);
            w = m_k;
            double best_angle = INFINITY, best_d = INFINITY;
            for (size_t k = 0; k < n; k++) {
                if (k == concave || k == prev_k || k == next_k || ring[k] == v)
                    continue;
                double qx = xy[2 * ring[k]], qy = xy[2 * ring[k] + 1];
                double s1 = (px - ox) * (qy - oy) - (py - oy) * (qx - ox);
                double s2 = (mx - px) * (qy - py) - (my - py) * (qx - px);
                double s3 = (ox - mx) * (qy - my) - (oy - my) * (qx - mx);
                bool inside = side > 0 ? (s1 >= 0 && s2 >= 0 && s3 >= 0) : (s1 <= 0 && s2 <= 0 && s3 <= 0);
                if (!inside)
                    continue;
                double ql = hypot(qx - ox, qy - oy);
                if (ql == 0)
                    continue;
                double angle = atan2(fabs(s1), (qx - ox) * (px - ox) + (qy - oy) * (py - oy));
                if (angle < best_angle || (angle == best_angle && ql < best_d)) {
                    best_angle = angle;
                    best_d = ql;
                    w = k;
                }
            }
        }
        if (w == prev_k || w == next_k || w == concave) {
            geo_free(a, ring, ring_bytes);
            status = geo_fail(GEO_ERR_INVALID_DATA, "vector method: polygon is not simple");
            goto done;
        }
        /* piece A: v .. ring[w]   piece B: ring[w] .. v */
        size_t count_a = 0, count_b = 0;
        for (size_t k = concave;; k = (k + 1) % n) {
            if (!list_push(&pending, ring[k])) {
                geo_free(a, ring, ring_bytes);
                goto oom;
            }
            count_a++;
            if (k == w)
                break;
        }
        if (!list_push(&sizes, (uint32_t)count_a)) {
            geo_free(a, ring, ring_bytes);
            goto oom;
        }
        for (size_t k = w;; k = (k + 1) % n) {
            if (!list_push(&pending, ring[k])) {
                geo_free(a, ring, ring_bytes);
                goto oom;
            }
            count_b++;
            if (k == concave)
                break;
        }
        geo_free(a, ring, ring_bytes);
        if (!list_push(&sizes, (uint32_t)count_b))
            goto oom;
    }
    goto done;
oom:
    status = geo_fail_oom();
done:
    geo_free(a, pending.v, pending.cap * sizeof *pending.v);
    geo_free(a, sizes.v, sizes.cap * sizeof *sizes.v);
    return status;
}
