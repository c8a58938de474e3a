/* The closest-point-on-triangle kernel, checked against brute force: the
 * nearest of a dense sampling of the triangle and its edges, on random
 * triangles and on degenerate ones (repeated corners, collinear corners,
 * slivers), with the query point anywhere around them. */
#include "testutil.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "internal/closest_point.h"

static uint64_t next_random(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

static double uniform(uint64_t *state, double lo, double hi)
{
    return lo + (hi - lo) * ((next_random(state) >> 11) * (1.0 / 9007199254740992.0));
}

enum { GRID = 160, EDGE_STEPS = 4000 };

/* Smallest squared distance from p to a barycentric grid over the triangle
 * and to fine steps along its three edges; *spacing: how far any point of
 * the triangle can be from the nearest sample. */
static double brute_distance2(const double p[3], const float t[9], double *spacing)
{
    double best = INFINITY, longest = 0;
    for (int e = 0; e < 3; e++) {
        const float *u = t + e * 3, *v = t + ((e + 1) % 3) * 3;
        double len = 0;
        for (int k = 0; k < 3; k++)
            len += ((double)v[k] - u[k]) * ((double)v[k] - u[k]);
        longest = fmax(longest, sqrt(len));
        for (int s = 0; s <= EDGE_STEPS; s++) {
            double f = (double)s / EDGE_STEPS, d2 = 0;
            for (int k = 0; k < 3; k++) {
                double x = u[k] + f * ((double)v[k] - u[k]) - p[k];
                d2 += x * x;
            }
            best = fmin(best, d2);
        }
    }
    for (int i = 0; i <= GRID; i++)
        for (int j = 0; i + j <= GRID; j++) {
            double bu = (double)i / GRID, bv = (double)j / GRID, d2 = 0;
            for (int k = 0; k < 3; k++) {
                double x = (1 - bu - bv) * t[k] + bu * t[3 + k] + bv * t[6 + k] - p[k];
                d2 += x * x;
            }
            best = fmin(best, d2);
        }
    *spacing = longest / GRID;
    return best;
}

/* The kernel's answer is finite, its point is where its distance says, no
 * sample is nearer, and it is no farther than the sampling's spacing from
 * the nearest sample (the point lies on the triangle, not beyond it). */
static void check_point(const double p[3], const float t[9], double tolerance)
{
    double q[3] = {NAN, NAN, NAN};
    double d2 = geo_closest_point_triangle(p, t, t + 3, t + 6, q);
    assert_true(isfinite(d2) && d2 >= 0);
    for (int k = 0; k < 3; k++)
        assert_true(isfinite(q[k]));
    double r2 = 0;
    for (int k = 0; k < 3; k++)
        r2 += (p[k] - q[k]) * (p[k] - q[k]);
    assert_true(fabs(r2 - d2) <= 1e-12 * (1 + d2));
    double spacing, brute2 = brute_distance2(p, t, &spacing);
    double d = sqrt(d2), brute = sqrt(brute2), slack = 1e-9 * (1 + brute) + tolerance * spacing * GRID;
    if (d > brute + slack || d < brute - spacing - slack)
        fail_msg("p (%g %g %g) triangle (%g %g %g | %g %g %g | %g %g %g): kernel %.17g, brute force %.17g",
                 p[0], p[1], p[2], t[0], t[1], t[2], t[3], t[4], t[5], t[6], t[7], t[8], d, brute);
    double qs, q_off2 = brute_distance2(q, t, &qs);
    assert_true(sqrt(q_off2) <= qs + 1e-9);
}

/* Query points around the triangle's bounds, and on its corners. */
static void check_triangle(const float t[9], uint64_t *rng, int points, double tolerance)
{
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++) {
        lo[k] = fmin(fmin(t[k], t[3 + k]), t[6 + k]);
        hi[k] = fmax(fmax(t[k], t[3 + k]), t[6 + k]);
    }
    double pad = 0;
    for (int k = 0; k < 3; k++)
        pad = fmax(pad, hi[k] - lo[k]);
    pad = pad > 0 ? pad : 1;
    for (int i = 0; i < points; i++) {
        double p[3];
        for (int k = 0; k < 3; k++)
            p[k] = uniform(rng, lo[k] - pad, hi[k] + pad);
        check_point(p, t, tolerance);
    }
    for (int c = 0; c < 3; c++) {
        double p[3] = {t[c * 3], t[c * 3 + 1], t[c * 3 + 2]};
        check_point(p, t, tolerance);
    }
}

static void test_random_triangles(void **state)
{
    (void)state;
    uint64_t rng = 1;
    for (int n = 0; n < 150; n++) {
        float t[9];
        for (int k = 0; k < 9; k++)
            t[k] = (float)uniform(&rng, -1, 1);
        check_triangle(t, &rng, 12, 0);
    }
}

static void test_repeated_corners(void **state)
{
    (void)state;
    uint64_t rng = 2;
    for (int n = 0; n < 40; n++) {
        float u[3], v[3];
        for (int k = 0; k < 3; k++) {
            u[k] = (float)uniform(&rng, -1, 1);
            v[k] = (float)uniform(&rng, -1, 1);
        }
        /* a == b, b == c, a == c, and all three one point */
        float t[4][9];
        for (int k = 0; k < 3; k++) {
            t[0][k] = u[k], t[0][3 + k] = u[k], t[0][6 + k] = v[k];
            t[1][k] = u[k], t[1][3 + k] = v[k], t[1][6 + k] = v[k];
            t[2][k] = u[k], t[2][3 + k] = v[k], t[2][6 + k] = u[k];
            t[3][k] = u[k], t[3][3 + k] = u[k], t[3][6 + k] = u[k];
        }
        for (int c = 0; c < 4; c++)
            check_triangle(t[c], &rng, 8, 0);
    }
}

/* Ericson's solve without the guards divides 0 by 0 here: a == b and p
 * beyond a along ac. */
static void test_repeated_corner_regression(void **state)
{
    (void)state;
    const float t[9] = {0, 0, 0, 0, 0, 0, 2, 0, 0};
    double p[3] = {1, 1, 0}, q[3];
    double d2 = geo_closest_point_triangle(p, t, t + 3, t + 6, q);
    assert_true(d2 == 1.0);
    assert_true(q[0] == 1.0 && q[1] == 0.0 && q[2] == 0.0);
}

static void test_collinear_corners(void **state)
{
    (void)state;
    uint64_t rng = 3;
    /* Exactly collinear (small integer multiples), in every order along the line. */
    const float dir[3] = {1, 2, 3};
    const float at[6][3] = {{0, 1, 3}, {0, 3, 1}, {1, 0, 3}, {1, 3, 0}, {3, 0, 1}, {3, 1, 0}};
    for (int o = 0; o < 6; o++) {
        float t[9];
        for (int c = 0; c < 3; c++)
            for (int k = 0; k < 3; k++)
                t[c * 3 + k] = at[o][c] * dir[k] - 1.0f;
        check_triangle(t, &rng, 30, 0);
    }
    /* Collinear up to float rounding: the third corner interpolated. */
    for (int n = 0; n < 40; n++) {
        float t[9];
        for (int k = 0; k < 6; k++)
            t[k] = (float)uniform(&rng, -1, 1);
        double f = uniform(&rng, -0.5, 1.5);
        for (int k = 0; k < 3; k++)
            t[6 + k] = (float)(t[k] + f * ((double)t[3 + k] - t[k]));
        check_triangle(t, &rng, 10, 1e-5);
    }
}

static void test_slivers(void **state)
{
    (void)state;
    uint64_t rng = 4;
    /* Third corner off the line by 1e-3 .. 1e-7 of its length. */
    for (int n = 0; n < 60; n++) {
        float t[9];
        for (int k = 0; k < 6; k++)
            t[k] = (float)uniform(&rng, -1, 1);
        double f = uniform(&rng, -0.5, 1.5), off = pow(10.0, -uniform(&rng, 3, 7));
        for (int k = 0; k < 3; k++)
            t[6 + k] = (float)(t[k] + f * ((double)t[3 + k] - t[k]) + off * uniform(&rng, -1, 1));
        check_triangle(t, &rng, 10, 1e-5);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_random_triangles),
        cmocka_unit_test(test_repeated_corners),
        cmocka_unit_test(test_repeated_corner_regression),
        cmocka_unit_test(test_collinear_corners),
        cmocka_unit_test(test_slivers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
