/* Curves: evaluators agree with closed forms, forward differencing stays
 * within its error bound, splines interpolate and join as the theory says. */
#include "testutil.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geo/curve.h"

static uint64_t splitmix(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}
static double uniform(uint64_t *s) { return (double)(splitmix(s) >> 11) * (1.0 / 9007199254740992.0); }

static double dist3(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

/* Linear and quadratic precision of Bernstein polynomials: control points
 * b_i = (i/n, i(i-1)/(n(n-1)), 1) give exactly (u, u^2, 1) for any degree. */
static void test_bezier_precision(void **state)
{
    (void)state;
    for (uint32_t n = 2; n <= 12; n += 5) {
        double b[(GEO_BEZIER_MAX_DEGREE + 1) * 3], a[(GEO_BEZIER_MAX_DEGREE + 1) * 3];
        for (uint32_t i = 0; i <= n; i++) {
            b[i * 3] = (double)i / n;
            b[i * 3 + 1] = (double)i * (i - 1) / ((double)n * (n - 1));
            b[i * 3 + 2] = 1.0;
        }
        geo_bezier_to_power(b, n, a);
        for (int k = 0; k <= 20; k++) {
            double u = k / 20.0, p[3], q[3], r[3];
            geo_bezier_eval_casteljau(b, n, u, p);
            geo_bezier_eval_bernstein(b, n, u, q);
            geo_power_eval_horner(a, n, u, r);
            double expect[3] = {u, u * u, 1.0};
            assert_true(dist3(p, expect) < 1e-12);
            assert_true(dist3(q, expect) < 1e-12);
            assert_true(dist3(r, expect) < 1e-9);
        }
    }
    /* The quadratic and cubic fast paths against the book's explicit sums. */
    double q3[9] = {0, 0, 0, 1, 2, 0, 3, -1, 1};
    double c4[12] = {0, 0, 0, 1, 3, 0, 2, -1, 2, 4, 1, 0};
    for (int k = 0; k <= 10; k++) {
        double u = k / 10.0, s = 1 - u, p[3], e[3];
        geo_bezier_eval_quadratic(q3, u, p);
        for (int d = 0; d < 3; d++)
            e[d] = s * s * q3[d] + 2 * u * s * q3[3 + d] + u * u * q3[6 + d];
        assert_true(dist3(p, e) < 1e-14);
        geo_bezier_eval_cubic(c4, u, p);
        for (int d = 0; d < 3; d++)
            e[d] = c4[d] * s * s * s + c4[3 + d] * 3 * u * s * s + c4[6 + d] * 3 * s * u * u + c4[9 + d] * u * u * u;
        assert_true(dist3(p, e) < 1e-14);
    }
}

static void test_bezier_split_and_derivative(void **state)
{
    (void)state;
    uint64_t seed = 7;
    double b[6 * 3];
    for (int i = 0; i < 18; i++)
        b[i] = uniform(&seed) * 10 - 5;
    uint32_t n = 5;
    double left[18], right[18], deriv[15];
    double t = 0.3;
    geo_bezier_split(b, n, t, left, right);
    geo_bezier_derivative(b, n, deriv);
    for (int k = 0; k <= 10; k++) {
        double u = k / 10.0, p[3], q[3];
        geo_bezier_eval_casteljau(left, n, u, p);
        geo_bezier_eval_casteljau(b, n, u * t, q);
        assert_true(dist3(p, q) < 1e-12);
        geo_bezier_eval_casteljau(right, n, u, p);
        geo_bezier_eval_casteljau(b, n, t + u * (1 - t), q);
        assert_true(dist3(p, q) < 1e-12);
        /* derivative against a central difference */
        double h = 1e-5, pa[3], pb[3], fd[3], dv[3];
        geo_bezier_eval_casteljau(b, n, u - h, pa);
        geo_bezier_eval_casteljau(b, n, u + h, pb);
        for (int d = 0; d < 3; d++)
            fd[d] = (pb[d] - pa[d]) / (2 * h);
        geo_bezier_eval_casteljau(deriv, n - 1, u, dv);
        assert_true(dist3(fd, dv) < 1e-5);
    }
}

/* §8.14 acceptance: forward differencing deviates from direct evaluation by
 * at most 2e-6 of the curve's extent, at N = 4096 and beyond. */
static void test_forward_difference_error(void **state)
{
    (void)state;
    uint64_t seed = 42;
    const uint32_t degrees[] = {1, 2, 3, 5};
    const uint32_t steps[] = {1, 3, 7, 63, 64, 67, 128, 256, 4096, 100000};
    double worst_ratio = 0;
    for (size_t di = 0; di < 4; di++)
        for (size_t si = 0; si < 10; si++)
            for (int trial = 0; trial < 4; trial++) {
                uint32_t n = degrees[di], N = steps[si];
                double b[6 * 3], a[6 * 3];
                double offset = trial >= 2 ? 100.0 : 0.0; /* away from the origin */
                for (uint32_t i = 0; i < (n + 1) * 3; i++)
                    b[i] = offset + uniform(&seed) * 20 - 10;
                geo_bezier_to_power(b, n, a);
                float *out = malloc(((size_t)N + 1) * 12);
                assert_non_null(out);
                geo_power_forward_difference(a, n, N, out);
                double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
                for (uint32_t i = 0; i <= n; i++)
                    for (int d = 0; d < 3; d++) {
                        lo[d] = fmin(lo[d], b[i * 3 + d]);
                        hi[d] = fmax(hi[d], b[i * 3 + d]);
                    }
                double extent = dist3(lo, hi), worst = 0;
                for (uint32_t i = 0; i <= N; i++) {
                    /* direct evaluation delivers floats too: compare with its rounded result */
                    double p[3], q[3] = {out[i * 3], out[i * 3 + 1], out[i * 3 + 2]};
                    geo_bezier_eval_casteljau(b, n, (double)i / N, p);
                    for (int d = 0; d < 3; d++)
                        p[d] = (float)p[d];
                    worst = fmax(worst, dist3(p, q));
                }
                if (worst > 2e-6 * extent)
                    fail_msg("degree %u, N %u: deviation %g > 2e-6 * extent %g", n, N, worst, extent);
                worst_ratio = fmax(worst_ratio, worst / extent);
                free(out);
            }
    print_message("forward differencing: worst deviation %.2e x extent (bound 2e-6)\n", worst_ratio);
}

static geo_curve *make_curve(const float *pts, uint32_t count, geo_curve_type type, float tension,
                             geo_curve_parameterization param, bool closed)
{
    geo_curve_options o = geo_curve_options_default();
    o.type = type;
    o.tension = tension;
    o.parameterization = param;
    o.closed = closed;
    geo_curve *c;
    geo_stream s = {pts, 12};
    assert_geo_ok(geo_curve_create(s, count, &o, NULL, &c));
    return c;
}

static const float zigzag[] = {0, 0, 0, 1, 2, 0, 2, -1, 1, 4, 0.5f, 0, 4.2f, 0.6f, 0.3f, 6, -2, 1};

static void second_derivative(const geo_curve *c, uint32_t seg, bool at_end, double out[3])
{
    const double *b = c->control + (size_t)seg * 12;
    for (int d = 0; d < 3; d++)
        out[d] = at_end ? 6 * (b[3 + d] - 2 * b[6 + d] + b[9 + d]) : 6 * (b[d] - 2 * b[3 + d] + b[6 + d]);
}

static void test_catmull_rom_and_cardinal(void **state)
{
    (void)state;
    geo_curve *c = make_curve(zigzag, 6, GEO_CURVE_CATMULL_ROM, 0, GEO_PARAM_UNIFORM, false);
    assert_int_equal(c->segment_count, 5);
    for (uint32_t k = 0; k < 6; k++) {
        double p[3], t[3];
        geo_curve_evaluate(c, k, p);
        double e[3] = {zigzag[k * 3], zigzag[k * 3 + 1], zigzag[k * 3 + 2]};
        assert_true(dist3(p, e) < 1e-12); /* interpolating */
        if (k > 0 && k < 5) {
            /* §8.10: the slope at a point is half the line between its neighbours */
            geo_curve_tangent(c, k, t);
            for (int d = 0; d < 3; d++)
                e[d] = 0.5 * ((double)zigzag[(k + 1) * 3 + d] - zigzag[(k - 1) * 3 + d]);
            assert_true(dist3(t, e) < 1e-12);
            assert_int_equal(geo_curve_join_continuity(c, k - 1, 1e-12), GEO_CONTINUITY_C1);
        }
    }
    /* The book's blending functions CAR_0..CAR_3 on segment 1 (p0..p3). */
    for (int i = 0; i <= 10; i++) {
        double u = i / 10.0, p[3], e[3];
        double w[4] = {-u * u * u / 2 + u * u - u / 2, 1.5 * u * u * u - 2.5 * u * u + 1,
                       -1.5 * u * u * u + 2 * u * u + u / 2, u * u * u / 2 - u * u / 2};
        for (int d = 0; d < 3; d++)
            e[d] = w[0] * zigzag[d] + w[1] * zigzag[3 + d] + w[2] * zigzag[6 + d] + w[3] * zigzag[9 + d];
        geo_curve_evaluate(c, 1 + u, p);
        assert_true(dist3(p, e) < 1e-12);
    }
    geo_curve_destroy(c);

    /* Tension 1: zero tangents, so the inner control points sit on the ends. */
    c = make_curve(zigzag, 6, GEO_CURVE_CARDINAL, 1, GEO_PARAM_UNIFORM, false);
    assert_true(dist3(c->control + 3, c->control) < 1e-15);
    geo_curve_destroy(c);

    /* Centripetal: still interpolating and G1 at every join; closed: 6 segments. */
    c = make_curve(zigzag, 6, GEO_CURVE_CATMULL_ROM, 0, GEO_PARAM_CENTRIPETAL, true);
    assert_int_equal(c->segment_count, 6);
    for (uint32_t k = 0; k < 6; k++) {
        double p[3], e[3] = {zigzag[k * 3], zigzag[k * 3 + 1], zigzag[k * 3 + 2]};
        geo_curve_evaluate(c, k, p);
        assert_true(dist3(p, e) < 1e-12);
        if (k + 1 < 6) {
            geo_continuity j = geo_curve_join_continuity(c, k, 1e-9);
            assert_true(j == GEO_CONTINUITY_G1 || j == GEO_CONTINUITY_C1);
        }
    }
    /* Closed: the last segment ends on the first point. */
    double p[3];
    geo_curve_evaluate(c, 6, p);
    double e0[3] = {0, 0, 0};
    assert_true(dist3(p, e0) < 1e-12);
    geo_curve_destroy(c);
}

static void test_natural_spline(void **state)
{
    (void)state;
    geo_curve *c = make_curve(zigzag, 6, GEO_CURVE_NATURAL, 0, GEO_PARAM_UNIFORM, false);
    assert_int_equal(c->segment_count, 5);
    for (uint32_t k = 0; k < 6; k++) {
        double p[3], e[3] = {zigzag[k * 3], zigzag[k * 3 + 1], zigzag[k * 3 + 2]};
        geo_curve_evaluate(c, k, p);
        assert_true(dist3(p, e) < 1e-12);
    }
    /* C2 at every join, zero curvature at the ends (§8.7). */
    for (uint32_t s = 0; s + 1 < 5; s++) {
        double a[3], b[3];
        assert_int_equal(geo_curve_join_continuity(c, s, 1e-9), GEO_CONTINUITY_C1);
        second_derivative(c, s, true, a);
        second_derivative(c, s + 1, false, b);
        assert_true(dist3(a, b) < 1e-9);
    }
    double z[3] = {0, 0, 0}, d2[3];
    second_derivative(c, 0, false, d2);
    assert_true(dist3(d2, z) < 1e-9);
    second_derivative(c, 4, true, d2);
    assert_true(dist3(d2, z) < 1e-9);
    geo_curve_destroy(c);

    /* Points on a line with uneven spacing and chordal knots: the line itself. */
    const float line[] = {0, 0, 0, 1, 1, 1, 3, 3, 3, 3.5f, 3.5f, 3.5f, 7, 7, 7};
    c = make_curve(line, 5, GEO_CURVE_NATURAL, 0, GEO_PARAM_CHORDAL, false);
    for (int i = 0; i <= 40; i++) {
        double p[3];
        geo_curve_evaluate(c, i / 10.0, p);
        assert_true(fabs(p[0] - p[1]) < 1e-12 && fabs(p[1] - p[2]) < 1e-12);
    }
    geo_curve_destroy(c);
}

static void test_bspline(void **state)
{
    (void)state;
    geo_curve *c = make_curve(zigzag, 6, GEO_CURVE_BSPLINE, 0, GEO_PARAM_UNIFORM, false);
    assert_int_equal(c->segment_count, 3);
    /* Against the uniform B-spline basis matrix (1/6)[u^3 u^2 u 1] M. */
    for (uint32_t s = 0; s < 3; s++)
        for (int i = 0; i <= 8; i++) {
            double u = i / 8.0, p[3], e[3];
            double w[4] = {(1 - u) * (1 - u) * (1 - u) / 6, (3 * u * u * u - 6 * u * u + 4) / 6,
                           (-3 * u * u * u + 3 * u * u + 3 * u + 1) / 6, u * u * u / 6};
            for (int d = 0; d < 3; d++) {
                e[d] = 0;
                for (int k = 0; k < 4; k++)
                    e[d] += w[k] * zigzag[(s + k) * 3 + d];
            }
            geo_curve_evaluate(c, s + u, p);
            assert_true(dist3(p, e) < 1e-12);
        }
    for (uint32_t s = 0; s + 1 < 3; s++) {
        double a[3], b[3];
        assert_int_equal(geo_curve_join_continuity(c, s, 1e-9), GEO_CONTINUITY_C1);
        second_derivative(c, s, true, a);
        second_derivative(c, s + 1, false, b);
        assert_true(dist3(a, b) < 1e-9);
    }
    geo_curve_destroy(c);
}

static void test_hermite_and_joins(void **state)
{
    (void)state;
    const float pm[] = {0, 0, 0, 3, 0, 0, 1, 1, 0, 0, 3, 0, 2, 0, 0, 3, 0, 0};
    geo_curve *c = make_curve(pm, 6, GEO_CURVE_HERMITE, 0, GEO_PARAM_UNIFORM, false);
    assert_int_equal(c->segment_count, 2);
    double t[3], p[3];
    geo_curve_tangent(c, 0, t);
    double e[3] = {3, 0, 0};
    assert_true(dist3(t, e) < 1e-12);
    geo_curve_tangent(c, 1, t);
    double e1[3] = {0, 3, 0};
    assert_true(dist3(t, e1) < 1e-12);
    geo_curve_evaluate(c, 2, p);
    double e2[3] = {2, 0, 0};
    assert_true(dist3(p, e2) < 1e-12);
    geo_curve_destroy(c);

    /* Bézier chain (§8.9): a kinked join becomes C1 after smoothing, and G1 keeps lengths. */
    const float chain[] = {0, 0, 0, 1, 1, 0, 2, 1, 0, 3, 0, 0, 3.5f, 2, 0, 5, 1, 0, 6, 0, 0};
    c = make_curve(chain, 7, GEO_CURVE_BEZIER, 0, GEO_PARAM_UNIFORM, false);
    assert_int_equal(c->segment_count, 2);
    assert_int_equal(geo_curve_join_continuity(c, 0, 1e-9), GEO_CONTINUITY_C0);
    geo_curve_make_smooth(c, false);
    assert_int_equal(geo_curve_join_continuity(c, 0, 1e-9), GEO_CONTINUITY_G1);
    geo_curve_make_smooth(c, true);
    assert_int_equal(geo_curve_join_continuity(c, 0, 1e-9), GEO_CONTINUITY_C1);
    geo_curve_destroy(c);
}

/* Adaptive subdivision (§8.15): the polyline stays within tolerance of the
 * curve everywhere, including an S-shaped segment whose midpoint lies on its chord. */
static void test_adaptive(void **state)
{
    (void)state;
    const float s_curve[] = {0, 0, 0, 1, 1, 0, 2, -1, 0, 3, 0, 0};
    geo_curve *c = make_curve(s_curve, 4, GEO_CURVE_BEZIER, 0, GEO_PARAM_UNIFORM, false);
    const double tol = 1e-3;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    geo_flatten_options fo = geo_flatten_options_default();
    fo.tolerance = tol;
    geo_curve_stats st;
    assert_geo_ok(geo_curve_to_polyline(c, 0, &fo, m, &st));
    assert_int_equal(m->line_count, 1);
    assert_int_equal(st.points, m->vertex_count);
    assert_true(m->vertex_count > 8 && m->vertex_count < 400);
    /* Distance from dense curve samples to the polyline. */
    double worst = 0;
    for (int i = 0; i <= 2000; i++) {
        double p[3], best = 1e300;
        geo_curve_evaluate(c, i / 2000.0, p);
        for (uint32_t k = 0; k + 1 < m->vertex_count; k++) {
            const float *a = m->positions + k * 3, *b = a + 3;
            double ab[3], ap[3], l2 = 0, t = 0;
            for (int d = 0; d < 3; d++) {
                ab[d] = b[d] - a[d];
                ap[d] = p[d] - a[d];
                l2 += ab[d] * ab[d];
                t += ab[d] * ap[d];
            }
            t = l2 > 0 ? fmin(1, fmax(0, t / l2)) : 0;
            double q[3] = {a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]};
            best = fmin(best, dist3(p, q));
        }
        worst = fmax(worst, best);
    }
    assert_true(worst <= tol * 1.01);
    geo_mesh_destroy(m);
    geo_curve_destroy(c);
}

static void test_bad_input(void **state)
{
    (void)state;
    geo_curve *c;
    geo_curve_options o = geo_curve_options_default();
    float pts[15] = {0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0, 4, 0, 0};
    geo_stream s = {pts, 12};
    assert_int_equal(geo_curve_create(s, 5, &o, NULL, &c), GEO_ERR_INVALID_DATA); /* 5 != 3k+1 */
    assert_non_null(strstr(geo_last_error(), "3*k + 1"));
    o.degree = 4;
    assert_geo_ok(geo_curve_create(s, 5, &o, NULL, &c)); /* one quartic */
    assert_int_equal(c->segment_count, 1);
    geo_curve_destroy(c);
    o.type = GEO_CURVE_HERMITE;
    assert_int_equal(geo_curve_create(s, 5, &o, NULL, &c), GEO_ERR_INVALID_DATA);
    o.type = GEO_CURVE_BSPLINE;
    assert_int_equal(geo_curve_create(s, 3, &o, NULL, &c), GEO_ERR_INVALID_DATA);
    o.type = GEO_CURVE_NATURAL;
    o.closed = true;
    assert_int_equal(geo_curve_create(s, 5, &o, NULL, &c), GEO_ERR_INVALID_ARGUMENT);
    o.closed = false;
    pts[4] = NAN;
    o.type = GEO_CURVE_CATMULL_ROM;
    assert_int_equal(geo_curve_create(s, 5, &o, NULL, &c), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "point 1"));
    assert_null(c);
}

/* Type, knot spacing and evaluation-method names both ways; unknown ones refused. */
static void test_names(void **state)
{
    (void)state;
    for (int v = GEO_CURVE_BEZIER; v <= GEO_CURVE_HERMITE; v++) {
        geo_curve_type back = GEO_CURVE_BEZIER;
        assert_int_equal(geo_curve_type_from_name(geo_curve_type_name((geo_curve_type)v), &back), GEO_OK);
        assert_int_equal(back, v);
    }
    for (int v = GEO_PARAM_UNIFORM; v <= GEO_PARAM_CHORDAL; v++) {
        geo_curve_parameterization back = GEO_PARAM_UNIFORM;
        assert_int_equal(
            geo_curve_parameterization_from_name(geo_curve_parameterization_name((geo_curve_parameterization)v), &back),
            GEO_OK);
        assert_int_equal(back, v);
    }
    for (int v = GEO_EVAL_FORWARD_DIFFERENCE; v <= GEO_EVAL_HORNER; v++) {
        geo_eval_method back = GEO_EVAL_FORWARD_DIFFERENCE;
        assert_int_equal(geo_eval_method_from_name(geo_eval_method_name((geo_eval_method)v), &back), GEO_OK);
        assert_int_equal(back, v);
    }
    geo_curve_type t = GEO_CURVE_NATURAL;
    assert_int_equal(geo_curve_type_from_name("nurbs", &t), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(t, GEO_CURVE_NATURAL);
    assert_string_equal(geo_last_error(),
                        "unknown type 'nurbs' (expected bezier, catmull-rom, cardinal, bspline, natural or hermite)");
    geo_eval_method m = GEO_EVAL_HORNER;
    assert_int_equal(geo_eval_method_from_name("FD", &m), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(m, GEO_EVAL_HORNER);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_bezier_precision),
        cmocka_unit_test(test_bezier_split_and_derivative),
        cmocka_unit_test(test_forward_difference_error),
        cmocka_unit_test(test_catmull_rom_and_cardinal),
        cmocka_unit_test(test_natural_spline),
        cmocka_unit_test(test_bspline),
        cmocka_unit_test(test_hermite_and_joins),
        cmocka_unit_test(test_adaptive),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
