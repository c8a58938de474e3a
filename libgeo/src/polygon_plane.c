/* Planes, side tests and intersections (book §4.7, §4.8, §4.10, §4.11) and
 * splitting a polygon by a plane (§4.9). See geo/polygon.h. */
#include <math.h>
#include <string.h>

#include "geo/polygon.h"
#include "geo/vecmath.h"
#include "internal/error.h"
#ifdef GEO_HAVE_CGAL
#include "geo/cgal.h"
#endif

/* ---- planes and side tests --------------------------------------------- */

geo_status geo_plane_from_polygon(const float *positions, const uint32_t *index, uint32_t count,
                                  geo_plane *out)
{
    memset(out, 0, sizeof *out);
    if (count < 3)
        return geo_fail(GEO_ERR_INVALID_DATA, "polygon has %u corners (need at least 3)", count);
    double n[3] = {0, 0, 0}, c[3] = {0, 0, 0};
    for (uint32_t i = 0; i < count; i++) {
        const float *p = positions + 3 * (size_t)(index ? index[i] : i);
        const float *q = positions + 3 * (size_t)(index ? index[(i + 1) % count] : (i + 1) % count);
        /* Newell: each edge contributes the area of its projection on the
         * three coordinate planes. */
        n[0] += ((double)p[1] - q[1]) * ((double)p[2] + q[2]);
        n[1] += ((double)p[2] - q[2]) * ((double)p[0] + q[0]);
        n[2] += ((double)p[0] - q[0]) * ((double)p[1] + q[1]);
        for (int k = 0; k < 3; k++)
            c[k] += p[k];
    }
    double len = geo_d3_length(n);
    if (!(len > 0) || !isfinite(len))
        return geo_fail(GEO_ERR_INVALID_DATA, "polygon has no area");
    for (int k = 0; k < 3; k++) {
        out->n[k] = n[k] / len;
        c[k] /= count;
    }
    out->d = -geo_d3_dot(out->n, c);
    return GEO_OK;
}

geo_status geo_plane_from_points(const double a[3], const double b[3], const double c[3], geo_plane *out)
{
    double u[3], v[3], n[3];
    geo_d3_sub(b, a, u);
    geo_d3_sub(c, a, v);
    geo_d3_cross(u, v, n);
    double len = geo_d3_length(n);
    memset(out, 0, sizeof *out);
    if (!(len > 0) || !isfinite(len))
        return geo_fail(GEO_ERR_INVALID_DATA, "points are collinear");
    for (int k = 0; k < 3; k++)
        out->n[k] = n[k] / len;
    out->d = -geo_d3_dot(out->n, a);
    return GEO_OK;
}

geo_side geo_plane_classify_point(const geo_plane *plane, const double p[3], double epsilon)
{
    double s = geo_plane_distance(plane, p);
    if (s > epsilon)
        return GEO_SIDE_FRONT;
    if (s < -epsilon)
        return GEO_SIDE_BACK;
    return GEO_SIDE_ON;
}

geo_status geo_orient3d_exact(const double a[3], const double b[3], const double c[3], const double d[3],
                              geo_side *out)
{
#ifdef GEO_HAVE_CGAL
    int s = geo_cgal_orient3d(a, b, c, d);
    *out = s > 0 ? GEO_SIDE_FRONT : s < 0 ? GEO_SIDE_BACK : GEO_SIDE_ON;
    return GEO_OK;
#else
    (void)a; (void)b; (void)c; (void)d;
    *out = GEO_SIDE_ON;
    return geo_fail(GEO_ERR_UNSUPPORTED, "exact predicates need CGAL (built with GEO_WITH_CGAL=OFF)");
#endif
}

geo_status geo_orient2d_exact(const double a[2], const double b[2], const double c[2], geo_side *out)
{
#ifdef GEO_HAVE_CGAL
    int s = geo_cgal_orient2d(a, b, c);
    *out = s > 0 ? GEO_SIDE_FRONT : s < 0 ? GEO_SIDE_BACK : GEO_SIDE_ON;
    return GEO_OK;
#else
    (void)a; (void)b; (void)c;
    *out = GEO_SIDE_ON;
    return geo_fail(GEO_ERR_UNSUPPORTED, "exact predicates need CGAL (built with GEO_WITH_CGAL=OFF)");
#endif
}

bool geo_segment_plane_intersect(const double a[3], const double b[3], const geo_plane *plane, double *mu,
                                 double point[3])
{
    double ab[3];
    geo_d3_sub(b, a, ab);
    double denom = geo_d3_dot(plane->n, ab);
    if (denom == 0.0)
        return false;
    /* §4.8: mu = (-D - n·a) / (n·ab) */
    double m = (-plane->d - geo_d3_dot(plane->n, a)) / denom;
    if (!(m >= 0.0 && m <= 1.0))
        return false;
    if (mu)
        *mu = m;
    if (point)
        for (int k = 0; k < 3; k++)
            point[k] = a[k] + ab[k] * m;
    return true;
}

bool geo_ray_triangle_intersect(const double origin[3], const double dir[3], const double a[3],
                                const double b[3], const double c[3], double *t, double *u, double *v)
{
    /* §4.10: write the hit as a + mu1 ab + mu2 ac and solve for (t, mu1,
     * mu2) at once (Cramer's rule on the 3x3 system, Möller–Trumbore's
     * arrangement), which is the book's barycentric test without forming
     * the plane first. */
    double e1[3], e2[3], p[3];
    geo_d3_sub(b, a, e1);
    geo_d3_sub(c, a, e2);
    geo_d3_cross(dir, e2, p);
    double det = geo_d3_dot(e1, p);
    if (det == 0.0 || !isfinite(det))
        return false;
    double inv = 1.0 / det;
    double s[3], q[3];
    geo_d3_sub(origin, a, s);
    double mu1 = geo_d3_dot(s, p) * inv;
    if (mu1 < 0.0 || mu1 > 1.0)
        return false;
    geo_d3_cross(s, e1, q);
    double mu2 = geo_d3_dot(dir, q) * inv;
    if (mu2 < 0.0 || mu1 + mu2 > 1.0)
        return false;
    double tt = geo_d3_dot(e2, q) * inv;
    if (tt < 0.0)
        return false;
    if (t)
        *t = tt;
    if (u)
        *u = mu1;
    if (v)
        *v = mu2;
    return true;
}

int geo_line_sphere_intersect(const double origin[3], const double dir[3], const double center[3],
                              double radius, double mu[2])
{
    /* §4.11 without assuming |v| = 1: mu^2 (v·v) - 2 mu (a·v) + a·a - r^2 = 0
     * with a = c - p0. */
    double a[3];
    geo_d3_sub(center, origin, a);
    double vv = geo_d3_dot(dir, dir);
    if (!(vv > 0))
        return 0;
    double av = geo_d3_dot(a, dir);
    double aa = geo_d3_dot(a, a);
    double disc = av * av - vv * (aa - radius * radius);
    if (disc < 0)
        return 0;
    if (disc == 0) {
        mu[0] = mu[1] = av / vv;
        return 1;
    }
    double s = sqrt(disc);
    mu[0] = (av - s) / vv;
    mu[1] = (av + s) / vv;
    return 2;
}

/* ---- splitting a polygon ------------------------------------------------ */

static bool attributes_finite(const geo_poly_vertex *v)
{
    float sum = 0; /* a non-finite term makes it NaN or infinite */
    for (int k = 0; k < 3; k++)
        sum += v->normal[k] * 0.0f;
    for (int k = 0; k < 2; k++)
        sum += v->uv[k] * 0.0f;
    for (int k = 0; k < 4; k++)
        sum += v->color[k] * 0.0f;
    return sum == 0.0f;
}

static void lerp_attributes_double(const geo_poly_vertex *a, const geo_poly_vertex *b, double t, geo_poly_vertex *out)
{
    double n[3], len = 0;
    for (int k = 0; k < 3; k++) {
        n[k] = a->normal[k] + ((double)b->normal[k] - a->normal[k]) * t;
        len += n[k] * n[k];
    }
    for (int k = 0; k < 3; k++)
        out->normal[k] = len > 0 && isfinite(len) ? (float)(n[k] / sqrt(len)) : 0.0f;
    for (int k = 0; k < 2; k++)
        out->uv[k] = (float)(a->uv[k] + ((double)b->uv[k] - a->uv[k]) * t);
    for (int k = 0; k < 4; k++)
        out->color[k] = (float)(a->color[k] + ((double)b->color[k] - a->color[k]) * t);
}

static void poly_vertex_lerp(const geo_poly_vertex *a, const geo_poly_vertex *b, double t, geo_poly_vertex *out)
{
    float tf = (float)t;
    for (int k = 0; k < 3; k++)
        out->position[k] = a->position[k] + (b->position[k] - a->position[k]) * t;
    double len = 0;
    for (int k = 0; k < 3; k++) {
        out->normal[k] = a->normal[k] + (b->normal[k] - a->normal[k]) * tf;
        len += (double)out->normal[k] * out->normal[k];
    }
    if (len > 0) {
        float s = (float)(1.0 / sqrt(len));
        for (int k = 0; k < 3; k++)
            out->normal[k] *= s;
    }
    for (int k = 0; k < 2; k++)
        out->uv[k] = a->uv[k] + (b->uv[k] - a->uv[k]) * tf;
    for (int k = 0; k < 4; k++)
        out->color[k] = a->color[k] + (b->color[k] - a->color[k]) * tf;
    /* Attributes of opposite signs near float's range overflow the float
     * difference: those are taken again in double (ordinary ones keep the
     * float expression's bits). */
    if (!attributes_finite(out))
        lerp_attributes_double(a, b, t, out);
}

static bool same_position(const geo_poly_vertex *a, const geo_poly_vertex *b)
{
    return a->position[0] == b->position[0] && a->position[1] == b->position[1] &&
           a->position[2] == b->position[2];
}

static void emit(geo_poly_vertex *out, uint32_t *count, const geo_poly_vertex *v)
{
    if (*count > 0 && same_position(&out[*count - 1], v))
        return;
    out[(*count)++] = *v;
}

static void finish_part(geo_poly_vertex *out, uint32_t *count)
{
    while (*count > 1 && same_position(&out[*count - 1], &out[0]))
        (*count)--;
    if (*count < 3)
        *count = 0;
}

static void newell_normal_d(const geo_poly_vertex *p, uint32_t n, double out[3])
{
    out[0] = out[1] = out[2] = 0;
    for (uint32_t i = 0; i < n; i++) {
        const double *a = p[i].position, *b = p[(i + 1) % n].position;
        out[0] += (a[1] - b[1]) * (a[2] + b[2]);
        out[1] += (a[2] - b[2]) * (a[0] + b[0]);
        out[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
}

/* The tolerance for corners of a polygon that is not in the plane: epsilon
 * is a distance measured within the polygon's own plane, from the line where
 * the two planes meet, so it shrinks with the sine of the angle between
 * them. A plane grazing a small polygon must not lump corners that are far
 * apart along the polygon into "on the plane" (that would make the front and
 * back parts overlap). */
static double inplane_epsilon(const double polygon_normal[3], const geo_plane *plane, double epsilon)
{
    const double *n = polygon_normal, *m = plane->n;
    double len = geo_d3_length(n);
    if (!(len > 0))
        return epsilon;
    double c[3];
    geo_d3_cross(n, m, c);
    double sine = geo_d3_length(c) / len;
    return epsilon * (sine < 1 ? sine : 1);
}

geo_split_result geo_polygon_split(const geo_poly_vertex *polygon, uint32_t count, const geo_plane *plane,
                                   double epsilon, const double *polygon_normal, geo_poly_vertex *front,
                                   uint32_t *front_count, geo_poly_vertex *back, uint32_t *back_count)
{
    *front_count = *back_count = 0;
    double n[3];
    if (polygon_normal)
        memcpy(n, polygon_normal, sizeof n);
    else
        newell_normal_d(polygon, count, n);
    bool coplanar = true;
    for (uint32_t i = 0; i < count && coplanar; i++)
        coplanar = fabs(geo_plane_distance(plane, polygon[i].position)) <= epsilon;
    if (coplanar) {
        bool facing = geo_d3_dot(n, plane->n) >= 0;
        geo_poly_vertex *dst = facing ? front : back;
        uint32_t *dst_count = facing ? front_count : back_count;
        for (uint32_t i = 0; i < count; i++)
            emit(dst, dst_count, &polygon[i]);
        finish_part(dst, dst_count);
        return facing ? GEO_SPLIT_COPLANAR_FRONT : GEO_SPLIT_COPLANAR_BACK;
    }
    double eps = inplane_epsilon(n, plane, epsilon);
    unsigned sides = 0;
    for (uint32_t i = 0; i < count; i++)
        sides |= (unsigned)geo_plane_classify_point(plane, polygon[i].position, eps);
    if (!(sides & GEO_SIDE_BACK)) {
        for (uint32_t i = 0; i < count; i++)
            emit(front, front_count, &polygon[i]);
        finish_part(front, front_count);
        return GEO_SPLIT_FRONT;
    }
    if (!(sides & GEO_SIDE_FRONT)) {
        for (uint32_t i = 0; i < count; i++)
            emit(back, back_count, &polygon[i]);
        finish_part(back, back_count);
        return GEO_SPLIT_BACK;
    }
    /* The book's walk (§4.9): previous := last; for each corner p, when the
     * segment previous→p changes side, its intersection goes to both
     * outputs; p then goes to its own side (both when it is on the plane). */
    uint32_t prev = count - 1;
    double prev_dist = geo_plane_distance(plane, polygon[prev].position);
    geo_side prev_side = geo_plane_classify_point(plane, polygon[prev].position, eps);
    for (uint32_t i = 0; i < count; i++) {
        const geo_poly_vertex *p = &polygon[i];
        double dist = geo_plane_distance(plane, p->position);
        geo_side side = geo_plane_classify_point(plane, p->position, eps);
        if ((prev_side == GEO_SIDE_FRONT && side == GEO_SIDE_BACK) ||
            (prev_side == GEO_SIDE_BACK && side == GEO_SIDE_FRONT)) {
            geo_poly_vertex s;
            double t = prev_dist / (prev_dist - dist);
            poly_vertex_lerp(&polygon[prev], p, t, &s);
            emit(front, front_count, &s);
            emit(back, back_count, &s);
        }
        if (side != GEO_SIDE_BACK)
            emit(front, front_count, p);
        if (side != GEO_SIDE_FRONT)
            emit(back, back_count, p);
        prev = i;
        prev_dist = dist;
        prev_side = side;
    }
    finish_part(front, front_count);
    finish_part(back, back_count);
    return GEO_SPLIT_SPANNING;
}
