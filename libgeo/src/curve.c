/* Curves: Bézier chains built from every spline type, and their evaluation
 * (book §8.7–8.11, §8.14–8.15). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "geo/curve.h"
#include "geo/vecmath.h"
#include "internal/alloc.h"
#include "internal/enum_names.h"
#include "internal/error.h"
#include "internal/format_io.h"
#include "internal/float_text.h"
#include "internal/forward_difference.h"
#include "internal/output.h"

/* ---- single Bézier segments ------------------------------------------------ */

void geo_bezier_eval_casteljau(const double *control, uint32_t degree, double u, double out[3])
{
    double tmp[(GEO_BEZIER_MAX_DEGREE + 1) * 3];
    if (degree > GEO_BEZIER_MAX_DEGREE)
        degree = GEO_BEZIER_MAX_DEGREE;
    memcpy(tmp, control, (size_t)(degree + 1) * 3 * sizeof(double));
    /* Interpolation of interpolations (§8.9): each level lerps neighbours. */
    for (uint32_t level = degree; level > 0; level--)
        for (uint32_t i = 0; i < level; i++)
            for (int c = 0; c < 3; c++)
                tmp[i * 3 + c] += (tmp[(i + 1) * 3 + c] - tmp[i * 3 + c]) * u;
    out[0] = tmp[0];
    out[1] = tmp[1];
    out[2] = tmp[2];
}

void geo_bezier_eval_bernstein(const double *control, uint32_t degree, double u, double out[3])
{
    /* BEZ_{i,n}(u) = C(n,i) u^i (1-u)^(n-i), built from running powers so
     * each weight costs a few multiplications. */
    double s = 1.0 - u;
    double upow[GEO_BEZIER_MAX_DEGREE + 1], spow[GEO_BEZIER_MAX_DEGREE + 1];
    if (degree > GEO_BEZIER_MAX_DEGREE)
        degree = GEO_BEZIER_MAX_DEGREE;
    upow[0] = spow[0] = 1.0;
    for (uint32_t i = 1; i <= degree; i++) {
        upow[i] = upow[i - 1] * u;
        spow[i] = spow[i - 1] * s;
    }
    double binom = 1.0;
    out[0] = out[1] = out[2] = 0.0;
    for (uint32_t i = 0; i <= degree; i++) {
        double w = binom * upow[i] * spow[degree - i];
        for (int c = 0; c < 3; c++)
            out[c] += w * control[i * 3 + c];
        binom = binom * (double)(degree - i) / (double)(i + 1);
    }
}

void geo_bezier_eval_quadratic(const double control[9], double u, double out[3])
{
    double s = 1.0 - u;
    double w0 = s * s, w1 = 2.0 * u * s, w2 = u * u;
    for (int c = 0; c < 3; c++)
        out[c] = w0 * control[c] + w1 * control[3 + c] + w2 * control[6 + c];
}

void geo_bezier_eval_cubic(const double control[12], double u, double out[3])
{
    double s = 1.0 - u;
    double w0 = s * s * s, w1 = 3.0 * u * s * s, w2 = 3.0 * s * u * u, w3 = u * u * u;
    for (int c = 0; c < 3; c++)
        out[c] = w0 * control[c] + w1 * control[3 + c] + w2 * control[6 + c] + w3 * control[9 + c];
}

void geo_bezier_to_power(const double *control, uint32_t degree, double *out)
{
    /* a_k = C(n,k) * sum_i (-1)^(k-i) C(k,i) b_i  (the k-th forward difference of the b's). */
    double diff[(GEO_BEZIER_MAX_DEGREE + 1) * 3];
    if (degree > GEO_BEZIER_MAX_DEGREE)
        degree = GEO_BEZIER_MAX_DEGREE;
    memcpy(diff, control, (size_t)(degree + 1) * 3 * sizeof(double));
    double binom = 1.0;
    for (uint32_t k = 0; k <= degree; k++) {
        for (int c = 0; c < 3; c++)
            out[k * 3 + c] = binom * diff[c];
        for (uint32_t i = 0; i + k < degree; i++)
            for (int c = 0; c < 3; c++)
                diff[i * 3 + c] = diff[(i + 1) * 3 + c] - diff[i * 3 + c];
        binom = binom * (double)(degree - k) / (double)(k + 1);
    }
}

void geo_power_eval_horner(const double *a, uint32_t degree, double u, double out[3])
{
    /* ((a_n u + a_{n-1}) u + ...) u + a_0 (§8.14): n multiplications, n additions. */
    for (int c = 0; c < 3; c++) {
        double v = a[degree * 3 + c];
        for (uint32_t k = degree; k-- > 0;)
            v = v * u + a[k * 3 + c];
        out[c] = v;
    }
}

void geo_bezier_derivative(const double *control, uint32_t degree, double *out)
{
    for (uint32_t i = 0; i < degree; i++)
        for (int c = 0; c < 3; c++)
            out[i * 3 + c] = (double)degree * (control[(i + 1) * 3 + c] - control[i * 3 + c]);
}

void geo_bezier_split(const double *control, uint32_t degree, double u, double *left, double *right)
{
    double tmp[(GEO_BEZIER_MAX_DEGREE + 1) * 3];
    if (degree > GEO_BEZIER_MAX_DEGREE)
        degree = GEO_BEZIER_MAX_DEGREE;
    memcpy(tmp, control, (size_t)(degree + 1) * 3 * sizeof(double));
    /* The de Casteljau triangle's left edge is the left half, its right edge the right half. */
    for (uint32_t level = 0; level <= degree; level++) {
        uint32_t n = degree - level; /* points remaining minus one */
        if (left)
            memcpy(left + level * 3, tmp, 3 * sizeof(double));
        if (right)
            memcpy(right + n * 3, tmp + n * 3, 3 * sizeof(double));
        for (uint32_t i = 0; i < n; i++)
            for (int c = 0; c < 3; c++)
                tmp[i * 3 + c] += (tmp[(i + 1) * 3 + c] - tmp[i * 3 + c]) * u;
    }
}

/* ---- forward differencing --------------------------------------------------- */

/* Restarts: every GEO_FD_BLOCK points the differences are set up afresh
 * from the polynomial (in double), so drift cannot build up at any N. */
#define FD_BLOCK GEO_FD_BLOCK

/* Initial differences Δ^k g(0), k = 0..degree, of g(i) = f(u0 + i*h) per
 * coordinate, computed analytically (never by differencing sampled values,
 * which would lose all precision in the high differences). */
static void fd_setup(const double *a, uint32_t degree, double u0, double h, double *delta)
{
    double c[(GEO_BEZIER_MAX_DEGREE + 1) * 3];
    memcpy(c, a, (size_t)(degree + 1) * 3 * sizeof(double));
    /* Taylor shift to u0 (repeated synthetic division), then scale by h^k. */
    for (uint32_t i = 0; i < degree; i++)
        for (uint32_t k = degree; k-- > i;)
            for (int d = 0; d < 3; d++)
                c[k * 3 + d] += u0 * c[(k + 1) * 3 + d];
    double hk = 1.0;
    for (uint32_t k = 0; k <= degree; k++) {
        for (int d = 0; d < 3; d++)
            c[k * 3 + d] *= hk;
        hk *= h;
    }
    if (degree == 3) { /* the book's cubic case, from the scaled coefficients */
        for (int d = 0; d < 3; d++) {
            delta[d] = c[d];
            delta[3 + d] = c[3 + d] + c[6 + d] + c[9 + d];
            delta[6 + d] = 2.0 * c[6 + d] + 6.0 * c[9 + d];
            delta[9 + d] = 6.0 * c[9 + d];
        }
        return;
    }
    /* Δ^k i^j at i = 0 is k! S(j, k) (Stirling numbers of the second kind). */
    double stirling[GEO_BEZIER_MAX_DEGREE + 1][GEO_BEZIER_MAX_DEGREE + 1];
    for (uint32_t j = 0; j <= degree; j++)
        for (uint32_t k = 0; k <= degree; k++)
            stirling[j][k] = j == 0 && k == 0 ? 1.0 : 0.0;
    for (uint32_t j = 1; j <= degree; j++)
        for (uint32_t k = 1; k <= j; k++)
            stirling[j][k] = (double)k * stirling[j - 1][k] + stirling[j - 1][k - 1];
    double factorial = 1.0;
    for (uint32_t k = 0; k <= degree; k++) {
        if (k > 0)
            factorial *= (double)k;
        for (int d = 0; d < 3; d++) {
            double sum = 0.0;
            for (uint32_t j = k; j <= degree; j++)
                sum += c[j * 3 + d] * stirling[j][k];
            delta[k * 3 + d] = sum * factorial;
        }
    }
}

/* One block, any degree: `count` points from u0. */
static void fd_block_generic(const double *a, uint32_t degree, double u0, double h, uint32_t count, float *out)
{
    double delta[(GEO_BEZIER_MAX_DEGREE + 1) * 3];
    fd_setup(a, degree, u0, h, delta);
    for (uint32_t i = 0; i < count; i++) {
        out[i * 3 + 0] = (float)delta[0];
        out[i * 3 + 1] = (float)delta[1];
        out[i * 3 + 2] = (float)delta[2];
        /* f += Δf; Δf += Δ²f; ... (§8.14: "three additions" per coordinate for a cubic) */
        for (uint32_t k = 0; k < degree; k++)
            for (int d = 0; d < 3; d++)
                delta[k * 3 + d] += delta[(k + 1) * 3 + d];
    }
}

/* One block of a cubic, `count` (a multiple of 4) points from
 * u0 with step h. Four consecutive points run side by side as four
 * difference chains with step 4h, so the state (12 floats each for f, its
 * first, second and third differences) has exactly the layout of the 12
 * output floats: the loop is three vector stores and nine vector additions
 * per 4 points. The chains accumulate in float, but only the offset from
 * the block's first point, which is small, and only for count/4 steps: the
 * error stays a few float ulps of the curve's travel within the block. */
static void fd_cubic_block4(const double *a, double u0, double h, uint32_t count, float *out)
{
    double delta[12];
    fd_setup(a, 3, u0, h, delta); /* f, Δf, Δ²f, Δ³f at u0 with step h */
    float base0[3] = {(float)delta[0], (float)delta[1], (float)delta[2]};
    float base[12], f[12], d1[12], d2[12], d3[12];
    for (uint32_t k = 0; k < 4; k++) {
        for (int c = 0; c < 3; c++) {
            double s1 = delta[3 + c], s2 = delta[6 + c], s3 = delta[9 + c];
            base[k * 3 + c] = base0[c];
            /* offsets from the rounded base, so the final addition restores it exactly */
            f[k * 3 + c] = (float)(delta[c] - (double)base0[c]);
            /* step-4h differences from step-h ones: E^4 - 1 = 4Δ + 6Δ² + 4Δ³ (+Δ⁴ = 0) */
            d1[k * 3 + c] = (float)(4 * s1 + 6 * s2 + 4 * s3);
            d2[k * 3 + c] = (float)(16 * s2 + 48 * s3);
            d3[k * 3 + c] = (float)(64 * s3);
        }
        /* advance the double state by one step h to the next lane's start */
        for (int c = 0; c < 3; c++) {
            delta[c] += delta[3 + c];
            delta[3 + c] += delta[6 + c];
            delta[6 + c] += delta[9 + c];
        }
    }
#if defined(__SSE2__)
    /* The compilers do not vectorise this reliably; spelled out it is 15
     * registers and 12 additions + 3 stores per 4 points. */
    __m128 b0 = _mm_loadu_ps(base), b1 = _mm_loadu_ps(base + 4), b2 = _mm_loadu_ps(base + 8);
    __m128 f0 = _mm_loadu_ps(f), f1 = _mm_loadu_ps(f + 4), f2 = _mm_loadu_ps(f + 8);
    __m128 p0 = _mm_loadu_ps(d1), p1 = _mm_loadu_ps(d1 + 4), p2 = _mm_loadu_ps(d1 + 8);
    __m128 q0 = _mm_loadu_ps(d2), q1 = _mm_loadu_ps(d2 + 4), q2 = _mm_loadu_ps(d2 + 8);
    __m128 r0 = _mm_loadu_ps(d3), r1 = _mm_loadu_ps(d3 + 4), r2 = _mm_loadu_ps(d3 + 8);
    for (uint32_t j = 0; j < count / 4; j++) {
        float *o = out + (size_t)j * 12;
        _mm_storeu_ps(o, _mm_add_ps(b0, f0));
        _mm_storeu_ps(o + 4, _mm_add_ps(b1, f1));
        _mm_storeu_ps(o + 8, _mm_add_ps(b2, f2));
        f0 = _mm_add_ps(f0, p0);
        f1 = _mm_add_ps(f1, p1);
        f2 = _mm_add_ps(f2, p2);
        p0 = _mm_add_ps(p0, q0);
        p1 = _mm_add_ps(p1, q1);
        p2 = _mm_add_ps(p2, q2);
        q0 = _mm_add_ps(q0, r0);
        q1 = _mm_add_ps(q1, r1);
        q2 = _mm_add_ps(q2, r2);
    }
#else
    for (uint32_t j = 0; j < count / 4; j++) {
        float *o = out + (size_t)j * 12;
        for (int k = 0; k < 12; k++)
            o[k] = base[k] + f[k];
        for (int k = 0; k < 12; k++) {
            f[k] += d1[k];
            d1[k] += d2[k];
            d2[k] += d3[k];
        }
    }
#endif
}

void geo_fd_cubic(const double *a, double u0, double h, uint32_t count, float *out)
{
    /* The float chains drift by about (points per block)^2 / (4 N) float
     * ulps of the curve's length; blocks of N/16 points (64 to 256) keep
     * that near 4 ulps whatever N is, while long blocks amortise the setup. */
    double per_unit = 1.0 / h;
    uint32_t block = per_unit >= 16.0 * FD_BLOCK ? FD_BLOCK
                     : per_unit <= 16.0 * 64 ? 64u
                                             : ((uint32_t)(per_unit / 16.0) & ~3u);
    uint32_t done = 0;
    while (count - done >= 4) {
        uint32_t n = count - done >= block ? block : (count - done) & ~3u;
        fd_cubic_block4(a, u0 + (double)done * h, h, n, out + (size_t)done * 3);
        done += n;
    }
    if (done < count)
        fd_block_generic(a, 3, u0 + (double)done * h, h, count - done, out + (size_t)done * 3);
}

void geo_power_forward_difference(const double *a, uint32_t degree, uint32_t steps, float *out)
{
    if (degree > GEO_BEZIER_MAX_DEGREE)
        degree = GEO_BEZIER_MAX_DEGREE;
    if (steps == 0) {
        for (int d = 0; d < 3; d++)
            out[d] = (float)a[d];
        return;
    }
    double h = 1.0 / (double)steps;
    uint64_t total = (uint64_t)steps + 1, done = 0;
    if (degree == 3) {
        geo_fd_cubic(a, 0.0, h, (uint32_t)total, out);
        return;
    }
    while (done < total) {
        uint32_t n = total - done < FD_BLOCK ? (uint32_t)(total - done) : FD_BLOCK;
        fd_block_generic(a, degree, (double)done * h, h, n, out + done * 3);
        done += n;
    }
}

void geo_hermite_to_bezier(const double p0[3], const double m0[3], const double p1[3], const double m1[3],
                           double out[12])
{
    for (int c = 0; c < 3; c++) {
        out[c] = p0[c];
        out[3 + c] = p0[c] + m0[c] / 3.0;
        out[6 + c] = p1[c] - m1[c] / 3.0;
        out[9 + c] = p1[c];
    }
}

/* ---- building chains ----------------------------------------------------------- */

static const char *const type_names[] = {[GEO_CURVE_BEZIER] = "bezier",   [GEO_CURVE_CATMULL_ROM] = "catmull-rom",
                                         [GEO_CURVE_CARDINAL] = "cardinal", [GEO_CURVE_BSPLINE] = "bspline",
                                         [GEO_CURVE_NATURAL] = "natural",   [GEO_CURVE_HERMITE] = "hermite"};
static const char *const param_names[] = {[GEO_PARAM_UNIFORM] = "uniform", [GEO_PARAM_CENTRIPETAL] = "centripetal",
                                          [GEO_PARAM_CHORDAL] = "chordal"};
static const char *const eval_names[] = {[GEO_EVAL_FORWARD_DIFFERENCE] = "fd", [GEO_EVAL_CASTELJAU] = "casteljau",
                                         [GEO_EVAL_BERNSTEIN] = "bernstein", [GEO_EVAL_HORNER] = "horner"};

const char *geo_curve_type_name(geo_curve_type type)
{
    return geo_enum_name(type_names, GEO_COUNT_OF(type_names), (int)type);
}

geo_status geo_curve_type_from_name(const char *name, geo_curve_type *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(type_names, GEO_COUNT_OF(type_names), "type", name, &value);
    if (!s)
        *out = (geo_curve_type)value;
    return s;
}

const char *geo_curve_parameterization_name(geo_curve_parameterization parameterization)
{
    return geo_enum_name(param_names, GEO_COUNT_OF(param_names), (int)parameterization);
}

geo_status geo_curve_parameterization_from_name(const char *name, geo_curve_parameterization *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(param_names, GEO_COUNT_OF(param_names), "parameterization", name, &value);
    if (!s)
        *out = (geo_curve_parameterization)value;
    return s;
}

const char *geo_eval_method_name(geo_eval_method method)
{
    return geo_enum_name(eval_names, GEO_COUNT_OF(eval_names), (int)method);
}

geo_status geo_eval_method_from_name(const char *name, geo_eval_method *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(eval_names, GEO_COUNT_OF(eval_names), "method", name, &value);
    if (!s)
        *out = (geo_eval_method)value;
    return s;
}

geo_curve_options geo_curve_options_default(void)
{
    geo_curve_options o;
    memset(&o, 0, sizeof o);
    o.degree = 3;
    return o;
}

geo_flatten_options geo_flatten_options_default(void)
{
    geo_flatten_options o;
    memset(&o, 0, sizeof o);
    return o;
}

static const char *type_name(geo_curve_type t)
{
    switch (t) {
    case GEO_CURVE_BEZIER: return "bezier";
    case GEO_CURVE_CATMULL_ROM: return "catmull-rom";
    case GEO_CURVE_CARDINAL: return "cardinal";
    case GEO_CURVE_BSPLINE: return "bspline";
    case GEO_CURVE_NATURAL: return "natural";
    case GEO_CURVE_HERMITE: return "hermite";
    }
    return "?";
}

static geo_status curve_alloc(const geo_allocator *allocator, uint32_t degree, uint64_t segments, geo_curve **out)
{
    if (segments == 0 || segments > (1u << 26))
        return geo_fail(GEO_ERR_LIMIT, "curve: %llu segments (1 to 2^26 supported)", (unsigned long long)segments);
    geo_curve *c = geo_alloc(allocator, sizeof *c);
    if (!c)
        return geo_fail_oom();
    c->degree = degree;
    c->segment_count = (uint32_t)segments;
    c->allocator = allocator;
    c->control = geo_alloc(allocator, geo_array_bytes(segments * (degree + 1) * 3, sizeof(double)));
    if (!c->control) {
        geo_free(allocator, c, sizeof *c);
        return geo_fail_oom();
    }
    *out = c;
    return GEO_OK;
}

void geo_curve_destroy(geo_curve *c)
{
    if (!c)
        return;
    geo_free(c->allocator, c->control, (size_t)c->segment_count * (c->degree + 1) * 3 * sizeof(double));
    geo_free(c->allocator, c, sizeof *c);
}

static double dist(const double *a, const double *b)
{
    double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    return sqrt(dx * dx + dy * dy + dz * dz);
}

/* Knot step between points a and b for the parameterisation (1 when uniform). */
static double knot_step(const double *a, const double *b, geo_curve_parameterization param, double floor_step)
{
    double d;
    switch (param) {
    case GEO_PARAM_CENTRIPETAL: d = sqrt(dist(a, b)); break;
    case GEO_PARAM_CHORDAL: d = dist(a, b); break;
    default: return 1.0;
    }
    /* Coincident points would divide by zero; a tiny step keeps the segment degenerate but finite. */
    return d > floor_step ? d : floor_step;
}

/* Cardinal / Catmull-Rom through pts (count points), with the end tangents
 * from reflected phantom points when open. Non-uniform knots use the
 * tangent of the Barry–Goldman pyramid (the centripetal Catmull-Rom of
 * Yuksel et al.), scaled per segment by its knot span. */
static geo_status build_cardinal(const double *pts, uint32_t count, const geo_curve_options *o, double scale,
                                 const geo_allocator *allocator, geo_curve **out)
{
    bool closed = o->closed;
    if (count < (closed ? 3u : 2u))
        return geo_fail(GEO_ERR_INVALID_DATA, "curve: %s needs at least %u points (got %u)",
                        type_name(o->type), closed ? 3u : 2u, count);
    uint32_t segs = closed ? count : count - 1;
    geo_curve *c;
    geo_status s = curve_alloc(allocator, 3, segs, &c);
    if (s)
        return s;
    double extent = 0.0;
    for (uint32_t i = 1; i < count; i++)
        extent += dist(pts + (i - 1) * 3, pts + i * 3);
    double floor_step = extent > 0 ? extent * 1e-12 : 1e-12;
    if (o->parameterization == GEO_PARAM_CENTRIPETAL)
        floor_step = sqrt(floor_step);

    /* Point k with wrap-around or reflected phantoms. */
#define PT(k, dst)                                                                                          \
    do {                                                                                                    \
        int64_t k_ = (k);                                                                                   \
        if (closed) {                                                                                       \
            k_ = ((k_ % (int64_t)count) + count) % count;                                                   \
            memcpy(dst, pts + k_ * 3, 3 * sizeof(double));                                                  \
        } else if (k_ < 0) {                                                                                \
            for (int c_ = 0; c_ < 3; c_++)                                                                  \
                dst[c_] = 2.0 * pts[c_] - pts[3 + c_];                                                      \
        } else if (k_ >= (int64_t)count) {                                                                  \
            for (int c_ = 0; c_ < 3; c_++)                                                                  \
                dst[c_] = 2.0 * pts[(count - 1) * 3 + c_] - pts[(count - 2) * 3 + c_];                       \
        } else {                                                                                            \
            memcpy(dst, pts + k_ * 3, 3 * sizeof(double));                                                  \
        }                                                                                                   \
    } while (0)

    for (uint32_t seg = 0; seg < segs; seg++) {
        double p[4][3];
        for (int k = 0; k < 4; k++)
            PT((int64_t)seg - 1 + k, p[k]);
        double t01 = knot_step(p[0], p[1], o->parameterization, floor_step);
        double t12 = knot_step(p[1], p[2], o->parameterization, floor_step);
        double t23 = knot_step(p[2], p[3], o->parameterization, floor_step);
        double m1[3], m2[3];
        for (int d = 0; d < 3; d++) {
            /* tangent at p1 and p2 with respect to the knot parameter, times the span t12 */
            double a1 = (p[1][d] - p[0][d]) / t01 - (p[2][d] - p[0][d]) / (t01 + t12) + (p[2][d] - p[1][d]) / t12;
            double a2 = (p[2][d] - p[1][d]) / t12 - (p[3][d] - p[1][d]) / (t12 + t23) + (p[3][d] - p[2][d]) / t23;
            m1[d] = scale * a1 * t12;
            m2[d] = scale * a2 * t12;
        }
        geo_hermite_to_bezier(p[1], m1, p[2], m2, c->control + (size_t)seg * 12);
    }
#undef PT
    *out = c;
    return GEO_OK;
}

static geo_status build_bspline(const double *pts, uint32_t count, bool closed, const geo_allocator *allocator,
                                geo_curve **out)
{
    uint32_t need = closed ? 3u : 4u;
    if (count < need)
        return geo_fail(GEO_ERR_INVALID_DATA, "curve: bspline needs at least %u points (got %u)", need, count);
    uint32_t segs = closed ? count : count - 3;
    geo_curve *c;
    geo_status s = curve_alloc(allocator, 3, segs, &c);
    if (s)
        return s;
    for (uint32_t seg = 0; seg < segs; seg++) {
        const double *p[4];
        for (uint32_t k = 0; k < 4; k++)
            p[k] = pts + (size_t)((seg + k) % count) * 3;
        double *b = c->control + (size_t)seg * 12;
        /* Uniform cubic B-spline segment in Bézier form (Boehm). */
        for (int d = 0; d < 3; d++) {
            b[d] = (p[0][d] + 4.0 * p[1][d] + p[2][d]) / 6.0;
            b[3 + d] = (2.0 * p[1][d] + p[2][d]) / 3.0;
            b[6 + d] = (p[1][d] + 2.0 * p[2][d]) / 3.0;
            b[9 + d] = (p[1][d] + 4.0 * p[2][d] + p[3][d]) / 6.0;
        }
    }
    *out = c;
    return GEO_OK;
}

/* Natural cubic spline (§8.7): C2, zero second derivative at both ends. The
 * unknowns are the tangents D_i; continuity of the second derivative gives a
 * tridiagonal system, solved by the Thomas algorithm (diagonally dominant,
 * so no pivoting is needed). */
static geo_status build_natural(const double *pts, uint32_t count, const geo_curve_options *o,
                                const geo_allocator *allocator, geo_curve **out)
{
    if (o->closed)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "curve: closed natural splines are not supported");
    if (count < 2)
        return geo_fail(GEO_ERR_INVALID_DATA, "curve: natural spline needs at least 2 points (got %u)", count);
    uint32_t n = count;
    double *h = geo_alloc(NULL, geo_array_bytes(n, sizeof(double)));
    double *cprime = geo_alloc(NULL, geo_array_bytes(n, sizeof(double)));
    double *D = geo_alloc(NULL, geo_array_bytes((uint64_t)n * 3, sizeof(double)));
    geo_curve *c = NULL;
    geo_status s = GEO_OK;
    if (!h || !cprime || !D) {
        s = geo_fail_oom();
        goto done;
    }
    double extent = 0.0;
    for (uint32_t i = 1; i < n; i++)
        extent += dist(pts + (i - 1) * 3, pts + i * 3);
    double floor_step = extent > 0 ? extent * 1e-12 : 1e-12;
    if (o->parameterization == GEO_PARAM_CENTRIPETAL)
        floor_step = sqrt(floor_step);
    for (uint32_t i = 0; i + 1 < n; i++)
        h[i] = knot_step(pts + i * 3, pts + (i + 1) * 3, o->parameterization, floor_step);
    for (int d = 0; d < 3; d++) {
        /* row i: a_i D_{i-1} + b_i D_i + c_i D_{i+1} = r_i; forward sweep keeps c'_i, d'_i */
        for (uint32_t i = 0; i < n; i++) {
            double a, b, cc, r;
            if (i == 0) {
                a = 0;
                b = 2;
                cc = 1;
                r = 3 * (pts[3 + d] - pts[d]) / h[0];
            } else if (i == n - 1) {
                a = 1;
                b = 2;
                cc = 0;
                r = 3 * (pts[i * 3 + d] - pts[(i - 1) * 3 + d]) / h[i - 1];
            } else {
                double hl = h[i - 1], hr = h[i];
                a = hr;
                b = 2 * (hl + hr);
                cc = hl;
                r = 3 * (hr * (pts[i * 3 + d] - pts[(i - 1) * 3 + d]) / hl +
                         hl * (pts[(i + 1) * 3 + d] - pts[i * 3 + d]) / hr);
            }
            double m = i > 0 ? b - a * cprime[i - 1] : b;
            cprime[i] = cc / m;
            D[i * 3 + d] = (r - (i > 0 ? a * D[(i - 1) * 3 + d] : 0.0)) / m;
        }
        for (uint32_t i = n - 1; i-- > 0;)
            D[i * 3 + d] -= cprime[i] * D[(i + 1) * 3 + d];
    }
    s = curve_alloc(allocator, 3, n - 1, &c);
    if (s)
        goto done;
    for (uint32_t i = 0; i + 1 < n; i++) {
        double m0[3], m1[3];
        for (int d = 0; d < 3; d++) {
            m0[d] = D[i * 3 + d] * h[i];
            m1[d] = D[(i + 1) * 3 + d] * h[i];
        }
        geo_hermite_to_bezier(pts + i * 3, m0, pts + (i + 1) * 3, m1, c->control + (size_t)i * 12);
    }
    *out = c;
done:
    geo_free(NULL, h, (size_t)n * sizeof(double));
    geo_free(NULL, cprime, (size_t)n * sizeof(double));
    geo_free(NULL, D, (size_t)n * 3 * sizeof(double));
    return s;
}

geo_status geo_curve_create(geo_stream points, uint32_t count, const geo_curve_options *options,
                            const geo_allocator *allocator, geo_curve **out)
{
    *out = NULL;
    geo_curve_options o = options ? *options : geo_curve_options_default();
    if (o.degree == 0)
        o.degree = 3;
    if (!isfinite(o.tension))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "curve: tension must be finite");
    if (count == 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "curve: no points");
    size_t stride = points.stride ? points.stride : 3 * sizeof(float);
    double *pts = geo_alloc(NULL, geo_array_bytes((uint64_t)count * 3, sizeof(double)));
    if (!pts)
        return geo_fail_oom();
    for (uint32_t i = 0; i < count; i++) {
        const float *p = (const float *)(const void *)((const char *)points.data + (size_t)i * stride);
        for (int d = 0; d < 3; d++) {
            if (!isfinite(p[d])) {
                geo_free(NULL, pts, (size_t)count * 3 * sizeof(double));
                return geo_fail(GEO_ERR_INVALID_DATA, "curve: point %u has a non-finite coordinate", i);
            }
            pts[i * 3 + d] = p[d];
        }
    }
    geo_status s = GEO_OK;
    switch (o.type) {
    case GEO_CURVE_BEZIER: {
        if (o.degree > GEO_BEZIER_MAX_DEGREE) {
            s = geo_fail(GEO_ERR_INVALID_ARGUMENT, "curve: Bézier degree %u exceeds %u", o.degree,
                         GEO_BEZIER_MAX_DEGREE);
            break;
        }
        if (count < o.degree + 1 || (count - 1) % o.degree != 0) {
            s = geo_fail(GEO_ERR_INVALID_DATA,
                         "curve: a chain of degree-%u Bézier segments needs %u*k + 1 points (got %u)", o.degree,
                         o.degree, count);
            break;
        }
        uint32_t segs = (count - 1) / o.degree;
        s = curve_alloc(allocator, o.degree, segs, out);
        if (s)
            break;
        for (uint32_t seg = 0; seg < segs; seg++)
            memcpy((*out)->control + (size_t)seg * (o.degree + 1) * 3, pts + (size_t)seg * o.degree * 3,
                   (size_t)(o.degree + 1) * 3 * sizeof(double));
        break;
    }
    case GEO_CURVE_CATMULL_ROM:
        s = build_cardinal(pts, count, &o, 1.0, allocator, out);
        break;
    case GEO_CURVE_CARDINAL:
        s = build_cardinal(pts, count, &o, 1.0 - (double)o.tension, allocator, out);
        break;
    case GEO_CURVE_BSPLINE:
        s = build_bspline(pts, count, o.closed, allocator, out);
        break;
    case GEO_CURVE_NATURAL:
        s = build_natural(pts, count, &o, allocator, out);
        break;
    case GEO_CURVE_HERMITE: {
        if (count < 4 || count % 2 != 0) {
            s = geo_fail(GEO_ERR_INVALID_DATA,
                         "curve: hermite needs an even number >= 4 of points (position, tangent pairs; got %u)",
                         count);
            break;
        }
        uint32_t segs = count / 2 - 1;
        s = curve_alloc(allocator, 3, segs, out);
        if (s)
            break;
        for (uint32_t seg = 0; seg < segs; seg++) {
            const double *q = pts + (size_t)seg * 6;
            geo_hermite_to_bezier(q, q + 3, q + 6, q + 9, (*out)->control + (size_t)seg * 12);
        }
        break;
    }
    default:
        s = geo_fail(GEO_ERR_INVALID_ARGUMENT, "curve: unknown type %d", (int)o.type);
    }
    geo_free(NULL, pts, (size_t)count * 3 * sizeof(double));
    return s;
}

/* ---- joins --------------------------------------------------------------------- */

static const double *seg_ctrl(const geo_curve *c, uint32_t s)
{
    return c->control + (size_t)s * (c->degree + 1) * 3;
}

geo_continuity geo_curve_join_continuity(const geo_curve *c, uint32_t segment, double tol)
{
    if (segment + 1 >= c->segment_count)
        return GEO_CONTINUITY_NONE;
    const double *a = seg_ctrl(c, segment), *b = seg_ctrl(c, segment + 1);
    uint32_t n = c->degree;
    const double *end = a + n * 3, *before = a + (n - 1) * 3, *start = b, *after = b + 3;
    if (dist(end, start) > tol)
        return GEO_CONTINUITY_NONE;
    double u[3], v[3];
    for (int d = 0; d < 3; d++) {
        u[d] = end[d] - before[d];
        v[d] = after[d] - start[d];
    }
    /* C1: equal derivative vectors (same degree, so equal control-polygon legs). */
    if (fabs(u[0] - v[0]) <= tol && fabs(u[1] - v[1]) <= tol && fabs(u[2] - v[2]) <= tol)
        return GEO_CONTINUITY_C1;
    double uxv[3];
    geo_d3_cross(u, v, uxv);
    double lu = geo_d3_length(u), lv = geo_d3_length(v), dot = geo_d3_dot(u, v);
    if (lu > 0 && lv > 0 && dot > 0 && geo_d3_length(uxv) <= tol * (lu > lv ? lu : lv))
        return GEO_CONTINUITY_G1;
    return GEO_CONTINUITY_C0;
}

void geo_curve_make_smooth(geo_curve *c, bool c1)
{
    uint32_t n = c->degree;
    for (uint32_t s = 0; s + 1 < c->segment_count; s++) {
        const double *a = seg_ctrl(c, s);
        double *b = c->control + (size_t)(s + 1) * (n + 1) * 3;
        const double *end = a + n * 3, *before = a + (n - 1) * 3;
        double u[3], lu = 0, lv = 0;
        for (int d = 0; d < 3; d++) {
            u[d] = end[d] - before[d];
            lu += u[d] * u[d];
            lv += (b[3 + d] - b[d]) * (b[3 + d] - b[d]);
        }
        lu = sqrt(lu);
        lv = sqrt(lv);
        double k = c1 || lu == 0 ? 1.0 : lv / lu;
        for (int d = 0; d < 3; d++) {
            b[d] = end[d];
            b[3 + d] = end[d] + u[d] * k;
        }
    }
}

/* ---- evaluation ------------------------------------------------------------------ */

static uint32_t locate(const geo_curve *c, double t, double *u)
{
    if (!(t > 0.0)) {
        *u = 0.0;
        return 0;
    }
    if (t >= (double)c->segment_count) {
        *u = 1.0;
        return c->segment_count - 1;
    }
    uint32_t s = (uint32_t)t;
    *u = t - (double)s;
    return s;
}

void geo_curve_evaluate(const geo_curve *c, double t, double out[3])
{
    double u;
    uint32_t s = locate(c, t, &u);
    geo_bezier_eval_casteljau(seg_ctrl(c, s), c->degree, u, out);
}

void geo_curve_tangent(const geo_curve *c, double t, double out[3])
{
    double u, d[GEO_BEZIER_MAX_DEGREE * 3];
    uint32_t s = locate(c, t, &u);
    if (c->degree == 0) {
        out[0] = out[1] = out[2] = 0;
        return;
    }
    geo_bezier_derivative(seg_ctrl(c, s), c->degree, d);
    geo_bezier_eval_casteljau(d, c->degree - 1, u, out);
}

double geo_curve_extent(const geo_curve *c)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    size_t n = (size_t)c->segment_count * (c->degree + 1);
    for (size_t i = 0; i < n; i++)
        for (int d = 0; d < 3; d++) {
            double v = c->control[i * 3 + d];
            lo[d] = v < lo[d] ? v : lo[d];
            hi[d] = v > hi[d] ? v : hi[d];
        }
    double e = 0;
    for (int d = 0; d < 3; d++)
        e += (hi[d] - lo[d]) * (hi[d] - lo[d]);
    return sqrt(e);
}

uint64_t geo_curve_sample_count(const geo_curve *c, uint32_t steps)
{
    return (uint64_t)c->segment_count * steps + 1;
}

geo_status geo_curve_sample(const geo_curve *c, uint32_t steps, geo_eval_method method, float *out)
{
    if (steps == 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "curve: steps per segment must be at least 1");
    uint32_t n = c->degree;
    double h = 1.0 / (double)steps;
    for (uint32_t s = 0; s < c->segment_count; s++) {
        const double *b = seg_ctrl(c, s);
        float *o = out + (size_t)s * steps * 3;
        double a[(GEO_BEZIER_MAX_DEGREE + 1) * 3];
        if (method == GEO_EVAL_HORNER || method == GEO_EVAL_FORWARD_DIFFERENCE)
            geo_bezier_to_power(b, n, a);
        if (method == GEO_EVAL_FORWARD_DIFFERENCE) {
            geo_power_forward_difference(a, n, steps, o);
            continue;
        }
        for (uint32_t i = 0; i <= steps; i++) {
            double u = (double)i * h, p[3];
            if (method == GEO_EVAL_HORNER)
                geo_power_eval_horner(a, n, u, p);
            else if (method == GEO_EVAL_BERNSTEIN)
                n == 3 ? geo_bezier_eval_cubic(b, u, p) : geo_bezier_eval_bernstein(b, n, u, p);
            else
                geo_bezier_eval_casteljau(b, n, u, p);
            o[i * 3 + 0] = (float)p[0];
            o[i * 3 + 1] = (float)p[1];
            o[i * 3 + 2] = (float)p[2];
        }
    }
    /* Segment ends are shared control points: write them exactly. */
    for (uint32_t s = 0; s < c->segment_count; s++) {
        const double *b = seg_ctrl(c, s);
        for (int d = 0; d < 3; d++)
            out[(size_t)s * steps * 3 + d] = (float)b[d];
    }
    const double *last = seg_ctrl(c, c->segment_count - 1) + (size_t)n * 3;
    for (int d = 0; d < 3; d++)
        out[(size_t)c->segment_count * steps * 3 + d] = (float)last[d];
    return GEO_OK;
}

/* ---- adaptive subdivision (§8.15) ------------------------------------------------ */

typedef struct flatten_state {
    geo_mesh *mesh;
    double tolerance;
    uint32_t max_depth;
    uint32_t depth_reached;
    double max_error;
    geo_status status;
} flatten_state;

static double point_line_distance(const double *p, const double *a, const double *b)
{
    double ab[3], ap[3], len2 = 0, t = 0;
    for (int d = 0; d < 3; d++) {
        ab[d] = b[d] - a[d];
        ap[d] = p[d] - a[d];
        len2 += ab[d] * ab[d];
        t += ab[d] * ap[d];
    }
    t = len2 > 0 ? t / len2 : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    double e = 0;
    for (int d = 0; d < 3; d++) {
        double q = ap[d] - t * ab[d];
        e += q * q;
    }
    return sqrt(e);
}

static void emit(flatten_state *st, const double *p)
{
    if (!st->status)
        st->status = geo_mesh_add_vertex(st->mesh, (float)p[0], (float)p[1], (float)p[2], NULL);
}

/* Recursive halving (§8.15). The book tests the midpoint against the chord;
 * an S-shaped piece can pass that test while bulging either side, so the
 * distance of every inner control point (which bounds the curve, by the
 * convex hull property) must be within tolerance too. Emits all points of
 * the piece except its first. */
static void flatten(flatten_state *st, const double *b, uint32_t n, uint32_t depth)
{
    double mid[3];
    geo_bezier_eval_casteljau(b, n, 0.5, mid);
    double mid_error = point_line_distance(mid, b, b + n * 3);
    double hull_error = 0;
    for (uint32_t i = 1; i < n; i++) {
        double e = point_line_distance(b + i * 3, b, b + n * 3);
        hull_error = e > hull_error ? e : hull_error;
    }
    if (depth >= st->max_depth || (mid_error <= st->tolerance && hull_error <= st->tolerance)) {
        if (mid_error > st->max_error)
            st->max_error = mid_error;
        if (depth > st->depth_reached)
            st->depth_reached = depth;
        emit(st, b + n * 3);
        return;
    }
    double left[(GEO_BEZIER_MAX_DEGREE + 1) * 3], right[(GEO_BEZIER_MAX_DEGREE + 1) * 3];
    geo_bezier_split(b, n, 0.5, left, right);
    flatten(st, left, n, depth + 1);
    if (!st->status)
        flatten(st, right, n, depth + 1);
}

geo_status geo_curve_to_polyline(const geo_curve *c, uint32_t steps, const geo_flatten_options *flatten_options,
                                 geo_mesh *mesh, geo_curve_stats *stats)
{
    if (stats)
        memset(stats, 0, sizeof *stats);
    uint32_t first = mesh->vertex_count;
    geo_status s = GEO_OK;
    uint32_t max_depth_reached = 0;
    double max_error = 0;
    if (steps > 0) {
        uint64_t n = geo_curve_sample_count(c, steps);
        if (n > (1u << 28))
            return geo_fail(GEO_ERR_LIMIT, "curve: %llu points requested (limit 2^28)", (unsigned long long)n);
        s = geo_mesh_add_vertices(mesh, (uint32_t)n, &first);
        if (s)
            return s;
        s = geo_curve_sample(c, steps, GEO_EVAL_FORWARD_DIFFERENCE, mesh->positions + (size_t)first * 3);
    } else {
        geo_flatten_options fo = flatten_options ? *flatten_options : geo_flatten_options_default();
        if (!(fo.tolerance >= 0) || !isfinite(fo.tolerance))
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "curve: tolerance must be a finite value >= 0");
        if (fo.max_depth > 24)
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "curve: max depth %u exceeds 24", fo.max_depth);
        flatten_state st = {mesh, fo.tolerance, fo.max_depth ? fo.max_depth : 16, 0, 0, GEO_OK};
        if (st.tolerance == 0)
            st.tolerance = 1e-3 * geo_curve_extent(c);
        emit(&st, c->control);
        for (uint32_t seg = 0; seg < c->segment_count && !st.status; seg++)
            flatten(&st, seg_ctrl(c, seg), c->degree, 0);
        s = st.status;
        max_depth_reached = st.depth_reached;
        max_error = st.max_error;
    }
    uint32_t count = mesh->vertex_count - first;
    /* Finite control points near the float limit can still evaluate past it. */
    for (size_t i = (size_t)first * 3; !s && i < (size_t)mesh->vertex_count * 3; i++)
        if (!isfinite(mesh->positions[i]))
            s = geo_fail(GEO_ERR_INVALID_DATA, "curve: polyline point %zu overflows the float range", i / 3 - first);
    if (!s) {
        uint32_t *idx = geo_alloc(NULL, geo_array_bytes(count, sizeof(uint32_t)));
        if (!idx)
            return geo_fail_oom();
        for (uint32_t i = 0; i < count; i++)
            idx[i] = first + i;
        s = geo_mesh_add_line(mesh, idx, count);
        geo_free(NULL, idx, (size_t)count * sizeof(uint32_t));
    }
    if (stats) {
        stats->points = count;
        stats->max_depth_reached = max_depth_reached;
        stats->max_chord_error = max_error;
    }
    return s;
}

/* ---- files ------------------------------------------------------------------------ */

void geo_points_free(const geo_allocator *allocator, float *points, uint32_t count)
{
    geo_free(allocator, points, (size_t)count * 3 * sizeof(float));
}

geo_status geo_points_read_memory(const void *data, size_t size, const char *name, const geo_allocator *allocator,
                                  float **points, uint32_t *count)
{
    *points = NULL;
    *count = 0;
    const char *p = data, *end = p + size;
    uint32_t n = 0, cap = 0, line = 0;
    float *pts = NULL;
    geo_status s = GEO_OK;
    while (p < end && !s) {
        line++;
        const char *eol = memchr(p, '\n', (size_t)(end - p));
        if (!eol)
            eol = end;
        const char *q = p;
        float v[3] = {0, 0, 0};
        int k = 0;
        for (;;) {
            while (q < eol && (*q == ' ' || *q == '\t' || *q == ',' || *q == '\r'))
                q++;
            if (q == eol || *q == '#')
                break;
            if (k == 3) {
                s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: more than 3 numbers on a line", name, line);
                break;
            }
            const char *next;
            if (!geo_parse_float(q, eol, &v[k], &next) ||
                (next < eol && !(*next == ' ' || *next == '\t' || *next == ',' || *next == '\r' || *next == '#'))) {
                s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: not a finite number: '%.*s'", name, line,
                             (int)((eol - q) > 32 ? 32 : (eol - q)), q);
                break;
            }
            k++;
            q = next;
        }
        if (!s && k == 1)
            s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: expected \"x y\" or \"x y z\", got one number", name, line);
        if (!s && k >= 2) {
            if (n == cap) {
                uint32_t nc = cap ? cap * 2 : 64;
                if (cap > (1u << 27)) {
                    s = geo_fail(GEO_ERR_LIMIT, "%s:%u: more than 2^28 points", name, line);
                    break;
                }
                float *np = geo_realloc(allocator, pts, (size_t)cap * 12, (size_t)nc * 12);
                if (!np) {
                    s = geo_fail_oom();
                    break;
                }
                pts = np;
                cap = nc;
            }
            memcpy(pts + (size_t)n * 3, v, sizeof v);
            n++;
        }
        p = eol < end ? eol + 1 : end;
    }
    if (!s && n == 0)
        s = geo_fail(GEO_ERR_INVALID_DATA, "%s: no points", name);
    if (s) {
        geo_free(allocator, pts, (size_t)cap * 12);
        return s;
    }
    /* Shrink to the exact size so geo_points_free knows it. */
    float *exact = geo_realloc(allocator, pts, (size_t)cap * 12, (size_t)n * 12);
    *points = exact ? exact : pts;
    if (!exact) {
        geo_free(allocator, pts, (size_t)cap * 12);
        return geo_fail_oom();
    }
    *count = n;
    return GEO_OK;
}

geo_status geo_points_read(const char *path, const geo_allocator *allocator, float **points, uint32_t *count)
{
    *points = NULL;
    *count = 0;
    char *buf;
    size_t len, capacity;
    geo_status s = geo_read_whole_file(allocator, path, 4, &buf, &len, &capacity);
    if (!s)
        s = geo_points_read_memory(buf, len, path, allocator, points, count);
    geo_free(allocator, buf, capacity);
    return s;
}

geo_status geo_polyline_write_svg(const char *path, const geo_mesh *mesh, uint32_t size)
{
    if (size == 0)
        size = 512;
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (uint32_t i = 0; i < mesh->vertex_count; i++)
        for (int d = 0; d < 2; d++) {
            double v = mesh->positions[(size_t)i * 3 + d];
            lo[d] = v < lo[d] ? v : lo[d];
            hi[d] = v > hi[d] ? v : hi[d];
        }
    if (mesh->vertex_count == 0)
        lo[0] = lo[1] = hi[0] = hi[1] = 0;
    double span = fmax(hi[0] - lo[0], hi[1] - lo[1]);
    double margin = 8, scale = span > 0 ? (size - 2 * margin) / span : 1;
    geo_output out;
    geo_status s = geo_output_open(&out, path, mesh->allocator);
    if (s)
        return s;
    FILE *f = out.file;
    char xb[GEO_FLOAT_TEXT_MAX], yb[GEO_FLOAT_TEXT_MAX];
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
               "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%u\" height=\"%u\" viewBox=\"0 0 %u %u\">\n"
               "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n",
            size, size, size, size);
#define SVG_XY(i)                                                                                  \
    do {                                                                                           \
        geo_format_float(xb, (float)(margin + (mesh->positions[(size_t)(i) * 3] - lo[0]) * scale)); \
        geo_format_float(yb, (float)(size - margin - (mesh->positions[(size_t)(i) * 3 + 1] - lo[1]) * scale)); \
    } while (0)
    for (uint32_t l = 0; l < mesh->line_count; l++) {
        fputs("<polyline fill=\"none\" stroke=\"black\" stroke-width=\"1.5\" points=\"", f);
        for (uint32_t k = mesh->line_offsets[l]; k < mesh->line_offsets[l + 1]; k++) {
            SVG_XY(mesh->line_indices[k]);
            fprintf(f, "%s%s,%s", k == mesh->line_offsets[l] ? "" : " ", xb, yb);
        }
        fputs("\"/>\n", f);
    }
    for (uint32_t k = 0; k < mesh->point_count; k++) {
        SVG_XY(mesh->point_indices[k]);
        fprintf(f, "<circle cx=\"%s\" cy=\"%s\" r=\"3\" fill=\"red\"/>\n", xb, yb);
    }
#undef SVG_XY
    fputs("</svg>\n", f);
    return geo_output_commit(&out);
}
