/* The double-array helpers of geo/vecmath.h: the same bits as the
 * expressions they replace (callers' outputs depend on it), output that may
 * alias an input, and a zero vector that normalizes to itself. */
#include "testutil.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "geo/vecmath.h"

static uint64_t next_random(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

static double uniform(uint64_t *state)
{
    return -1 + 2 * ((next_random(state) >> 11) * (1.0 / 9007199254740992.0));
}

static void test_same_bits_as_spelled_out(void **state)
{
    (void)state;
    uint64_t rng = 7;
    for (int n = 0; n < 1000; n++) {
        double a[3], b[3], out[3];
        for (int k = 0; k < 3; k++)
            a[k] = uniform(&rng) * 1e3, b[k] = uniform(&rng);
        double dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        double got = geo_d3_dot(a, b);
        assert_memory_equal(&got, &dot, sizeof dot);
        double cross[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
        geo_d3_cross(a, b, out);
        assert_memory_equal(out, cross, sizeof cross);
        double sub[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
        geo_d3_sub(a, b, out);
        assert_memory_equal(out, sub, sizeof sub);
        double len = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), unit[3] = {a[0] / len, a[1] / len, a[2] / len};
        got = geo_d3_length(a);
        assert_memory_equal(&got, &len, sizeof len);
        memcpy(out, a, sizeof out);
        geo_d3_normalize(out);
        assert_memory_equal(out, unit, sizeof unit);
    }
}

static void test_aliasing_and_zero(void **state)
{
    (void)state;
    double a[3] = {1, 2, 3}, b[3] = {-2, 0.5, 4};
    double expect[3];
    geo_d3_cross(a, b, expect);
    double c[3] = {1, 2, 3};
    geo_d3_cross(c, b, c);
    assert_memory_equal(c, expect, sizeof c);
    double d[3] = {-2, 0.5, 4};
    geo_d3_cross(a, d, d);
    assert_memory_equal(d, expect, sizeof d);
    double e[3] = {1, 2, 3};
    geo_d3_sub(e, b, e);
    assert_true(e[0] == 3 && e[1] == 1.5 && e[2] == -1);
    double zero[3] = {0, 0, 0};
    geo_d3_normalize(zero);
    assert_true(zero[0] == 0 && zero[1] == 0 && zero[2] == 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_bits_as_spelled_out),
        cmocka_unit_test(test_aliasing_and_zero),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
