/* The closest point on a triangle to a point: the one kernel for every
 * point-to-triangle distance in the library (compare's AABB tree, lod's
 * check against the source surface). Inline, and its rare paths inline too:
 * it is the innermost loop of its callers, and a call there would push their
 * loop state out of registers. */
#ifndef GEO_INTERNAL_CLOSEST_POINT_H
#define GEO_INTERNAL_CLOSEST_POINT_H

#include "geo/vecmath.h"

/* Below this sin² of the triangle's smallest angle (up to a constant
 * factor: the scale below is the longest edge's within 2x) the barycentric
 * solve of the interior case is mostly rounding: the triangle is narrower
 * than about 1e-6 of its length and its edges stand in for it. Exact
 * degenerates (collinear corners, repeated corners) land here too. */
#define GEO_CLOSEST_SLIVER 1e-12

/* Closest point to p on segment a + t (b - a), t in [0, 1], into q; the
 * squared distance. A zero-length segment is its point. */
static inline double geo_closest_point_segment(const double p[3], const double a[3], const double b[3], double q[3])
{
    double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    double len2 = geo_d3_dot(ab, ab), t = geo_d3_dot(ab, ap);
    t = len2 > 0 ? (t <= 0 ? 0 : (t >= len2 ? 1 : t / len2)) : 0;
    for (int k = 0; k < 3; k++)
        q[k] = a[k] + t * ab[k];
    double d[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
    return geo_d3_dot(d, d);
}

/* The triangle reduced to its boundary: the nearest of its three edges. */
static inline double geo_closest_point_edges(const double p[3], const double a[3], const double b[3],
                                             const double c[3], double q[3])
{
    double qa[3], qb[3];
    double best = geo_closest_point_segment(p, a, b, q);
    double d2 = geo_closest_point_segment(p, a, c, qa);
    if (d2 < best) {
        best = d2;
        q[0] = qa[0], q[1] = qa[1], q[2] = qa[2];
    }
    d2 = geo_closest_point_segment(p, b, c, qb);
    if (d2 < best) {
        best = d2;
        q[0] = qb[0], q[1] = qb[1], q[2] = qb[2];
    }
    return best;
}

/* Closest point q (never NULL) to p on triangle (fa, fb, fc), in double
 * from float corners; returns the squared distance. Ericson, Real-Time
 * Collision Detection, 5.1.5: the Voronoi region of the closest feature,
 * tested vertex A, B, edge AB, vertex C, edge AC, edge BC, then the face.
 * An edge's quotient has the edge's squared length below it, the difference
 * of its two dot products; an edge region whose two are both zero (a
 * zero-length edge) is skipped, and a face too thin for its solve to mean
 * anything takes the nearest edge, so a degenerate triangle is the segment
 * or point it collapses to, never NaN. Each guard is folded into a test
 * that was there already, to keep the common path as short as it was. The
 * order of every operation on the non-degenerate path is fixed: geo
 * compare's outputs hang on its bits. */
static inline double geo_closest_point_triangle(const double p[3], const float *fa, const float *fb,
                                                const float *fc, double q[3])
{
    double a[3], b[3], c[3], ab[3], ac[3], ap[3];
    for (int k = 0; k < 3; k++) {
        a[k] = fa[k], b[k] = fb[k], c[k] = fc[k];
        ab[k] = b[k] - a[k], ac[k] = c[k] - a[k], ap[k] = p[k] - a[k];
    }
    double d1 = geo_d3_dot(ab, ap), d2 = geo_d3_dot(ac, ap);
    double v, w;
    if (d1 <= 0 && d2 <= 0) {
        q[0] = a[0], q[1] = a[1], q[2] = a[2];
        goto done;
    }
    double bp[3] = {p[0] - b[0], p[1] - b[1], p[2] - b[2]};
    double d3 = geo_d3_dot(ab, bp), d4 = geo_d3_dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) {
        q[0] = b[0], q[1] = b[1], q[2] = b[2];
        goto done;
    }
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && (d1 > 0 ? d3 <= 0 : d1 == 0 && d3 < 0)) {
        v = d1 / (d1 - d3);
        for (int k = 0; k < 3; k++)
            q[k] = a[k] + v * ab[k];
        goto done;
    }
    double cp[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    double d5 = geo_d3_dot(ab, cp), d6 = geo_d3_dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) {
        q[0] = c[0], q[1] = c[1], q[2] = c[2];
        goto done;
    }
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && (d2 > 0 ? d6 <= 0 : d2 == 0 && d6 < 0)) {
        w = d2 / (d2 - d6);
        for (int k = 0; k < 3; k++)
            q[k] = a[k] + w * ac[k];
        goto done;
    }
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3 > 0 ? d5 - d6 >= 0 : d4 - d3 == 0 && d5 - d6 > 0)) {
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        for (int k = 0; k < 3; k++)
            q[k] = b[k] + w * (c[k] - b[k]);
        goto done;
    }
    {
        /* (d1 - d3) + (d2 - d6) = |ab|² + |ac|², between half and twice
         * the longest edge squared (|bc| <= |ab| + |ac|). */
        double den = va + vb + vc, edges2 = (d1 - d3) + (d2 - d6);
        if (!(den > GEO_CLOSEST_SLIVER * edges2 * edges2))
            return geo_closest_point_edges(p, a, b, c, q);
        double denom = 1.0 / den;
        v = vb * denom;
        w = vc * denom;
        for (int k = 0; k < 3; k++)
            q[k] = a[k] + ab[k] * v + ac[k] * w;
    }
done:;
    double d[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
    return geo_d3_dot(d, d);
}

#endif
