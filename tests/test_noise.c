/* Gradient noise: ranges, lattice behaviour, rows vs points, periodicity,
 * octave offsets against lattice pinning, continuity. */
#include "testutil.h"

#include <math.h>
#include <string.h>

#include "geo/noise.h"

/* A small independent sample generator for test coordinates. */
static double coord(uint32_t i, uint32_t salt)
{
    uint64_t z = ((uint64_t)salt << 32 | i) + 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) / 9007199254740992.0;
}

static void test_ranges(void **state)
{
    (void)state;
    float lo2 = 0, hi2 = 0, lo3 = 0, hi3 = 0, los = 0, his = 0, los3 = 0, his3 = 0;
    for (uint32_t i = 0; i < 200000; i++) {
        float x = (float)(coord(i, 1) * 512.0 - 256.0), y = (float)(coord(i, 2) * 512.0 - 256.0);
        float z = (float)(coord(i, 3) * 64.0);
        float p2 = geo_perlin2(x, y, 7), p3 = geo_perlin3(x, y, z, 7);
        float s2 = geo_simplex2(x, y, 7), s3 = geo_simplex3(x, y, z, 7);
        lo2 = fminf(lo2, p2); hi2 = fmaxf(hi2, p2);
        lo3 = fminf(lo3, p3); hi3 = fmaxf(hi3, p3);
        los = fminf(los, s2); his = fmaxf(his, s2);
        los3 = fminf(los3, s3); his3 = fmaxf(his3, s3);
    }
    assert_true(lo2 >= -1.0f && hi2 <= 1.0f);
    assert_true(lo3 >= -1.0f && hi3 <= 1.0f);
    assert_true(los >= -1.0f && his <= 1.0f);
    assert_true(los3 >= -1.0f && his3 <= 1.0f);
    /* The ranges are tight, not loose bounds: random samples get close. */
    assert_true(hi2 > 0.75f && lo2 < -0.75f);
    assert_true(hi3 > 0.7f && lo3 < -0.7f);
    assert_true(his > 0.7f && los < -0.7f);
    assert_true(his3 > 0.6f && los3 < -0.6f);
    /* Perlin 2D reaches 1 exactly where a cell's four gradients point at its centre. */
    float best = 0.0f;
    for (int cy = 0; cy < 200; cy++)
        for (int cx = 0; cx < 200; cx++)
            best = fmaxf(best, fabsf(geo_perlin2((float)cx + 0.5f, (float)cy + 0.5f, 3)));
    assert_true(best >= 0.999f);

    geo_fbm_options o = geo_fbm_options_default();
    for (int kind = 0; kind < 3; kind++) {
        o.kind = (geo_fbm_kind)kind;
        float lo = 1, hi = -1;
        for (uint32_t i = 0; i < 20000; i++) {
            float v = geo_fbm2((float)(coord(i, 4) * 64.0), (float)(coord(i, 5) * 64.0), &o, 11);
            lo = fminf(lo, v);
            hi = fmaxf(hi, v);
        }
        assert_true(hi <= 1.0f);
        assert_true(lo >= (kind == GEO_FBM_SUM ? -1.0f : 0.0f));
        assert_true(hi - lo > 0.3f);
    }
}

static void test_lattice_and_rows(void **state)
{
    (void)state;
    /* The textbook property: zero on the integer lattice (§9.6). */
    for (int y = -5; y < 5; y++)
        for (int x = -5; x < 5; x++) {
            assert_true(geo_perlin2((float)x, (float)y, 9) == 0.0f);
            assert_true(geo_perlin3((float)x, (float)y, 2.0f, 9) == 0.0f);
        }
    /* Rows are the point function, bit for bit, including cell crossings in
     * the vector path, negative coordinates and periodic wrapping. */
    const float steps[] = {0.01f, 0.13f, 0.37f, 0.9f, 2.5f, -0.3f};
    float row[1000];
    for (size_t k = 0; k < sizeof steps / sizeof *steps; k++) {
        float x0 = -7.3f, y = 3.77f;
        geo_perlin2_row(x0, steps[k], y, 1000, k == 2 ? 5 : 0, k == 2 ? 3 : 0, 42, row);
        for (uint32_t i = 0; i < 1000; i++) {
            float p = geo_perlin2_periodic(x0 + (float)i * steps[k], y, k == 2 ? 5 : 0, k == 2 ? 3 : 0, 42);
            if (memcmp(&p, &row[i], sizeof p))
                fail_msg("step %g sample %u: row %.9g point %.9g", (double)steps[k], i, (double)row[i], (double)p);
        }
    }
}

static void test_periodic(void **state)
{
    (void)state;
    for (uint32_t i = 0; i < 2000; i++) {
        float x = (float)(coord(i, 6) * 16.0), y = (float)(coord(i, 7) * 16.0);
        /* Exact coordinates: quarter steps so x + period is exact. */
        x = floorf(x * 4.0f) / 4.0f;
        y = floorf(y * 4.0f) / 4.0f;
        float a = geo_perlin2_periodic(x, y, 6, 5, 1);
        assert_true(a == geo_perlin2_periodic(x + 6.0f, y, 6, 5, 1));
        assert_true(a == geo_perlin2_periodic(x, y - 5.0f, 6, 5, 1));
    }
    /* Without the period, the same shift gives different values. */
    int same = 0;
    for (uint32_t i = 0; i < 200; i++) {
        float x = (float)i * 0.25f + 0.125f;
        same += geo_perlin2(x, 0.3f, 1) == geo_perlin2(x + 6.0f, 0.3f, 1);
    }
    assert_true(same < 10);
    /* Periodic fBm with integer lacunarity tiles too. */
    geo_fbm_options o = geo_fbm_options_default();
    o.period = 4;
    for (uint32_t i = 0; i < 500; i++) {
        float x = floorf((float)(coord(i, 8) * 4.0) * 64.0f) / 64.0f, y = 0.5f;
        float a = geo_fbm2(x, y, &o, 5), b = geo_fbm2(x + 4.0f, y, &o, 5);
        assert_float_equal(a, b, 1e-6);
    }
    o.lacunarity = 2.5f;
    geo_fbm_options r;
    assert_int_equal(geo_fbm_options_resolve(&o, &r), GEO_ERR_INVALID_ARGUMENT);
}

static void test_pinning(void **state)
{
    (void)state;
    /* Every octave of a textbook fBm is zero on the base lattice, so the sum
     * is pinned there; per-octave offsets remove that. */
    geo_fbm_options plain = geo_fbm_options_default(), offset = geo_fbm_options_default();
    plain.no_octave_offsets = true;
    int pinned = 0, zeros = 0;
    double sum2 = 0.0;
    for (int y = 0; y < 16; y++)
        for (int x = 0; x < 16; x++) {
            pinned += geo_fbm2((float)x, (float)y, &plain, 3) == 0.0f;
            float v = geo_fbm2((float)x, (float)y, &offset, 3);
            zeros += v == 0.0f;
            sum2 += (double)v * v;
        }
    assert_int_equal(pinned, 256);
    assert_int_equal(zeros, 0);
    assert_true(sqrt(sum2 / 256.0) > 0.05);
}

static void test_continuity(void **state)
{
    (void)state;
    /* C1 noise with bounded gradient: tiny steps give tiny changes, also
     * across cell borders (x crossing integers). */
    float worst = 0.0f;
    for (uint32_t i = 0; i < 20000; i++) {
        float x = (float)(i / 100) - 1e-3f + (float)(i % 100) * 2e-5f, y = (float)coord(i, 9) * 10.0f;
        float d = fabsf(geo_perlin2(x + 1e-3f, y, 4) - geo_perlin2(x, y, 4));
        worst = fmaxf(worst, d);
    }
    assert_true(worst < 4e-3f);
}

static void test_seeds(void **state)
{
    (void)state;
    int same = 0;
    for (uint32_t i = 0; i < 1000; i++) {
        float x = (float)coord(i, 10) * 50.0f, y = (float)coord(i, 11) * 50.0f;
        same += geo_perlin2(x, y, 1) == geo_perlin2(x, y, 2);
    }
    assert_true(same < 20);
    /* No 256-cell period (the hashed lattice has none). */
    int repeats = 0;
    for (uint32_t i = 0; i < 1000; i++) {
        float x = (float)coord(i, 12) * 8.0f + 0.5f;
        repeats += geo_perlin2(x, 0.5f, 1) == geo_perlin2(x + 256.0f, 0.5f, 1);
    }
    assert_true(repeats < 20);
}

/* The grid path shares its per-octave plan between rows; each of its rows
 * must still be exactly the row function's (and so the point function's at
 * the row start), for every kind, with and without a period, for cells
 * wider than a vector group and for octaves finer than one sample per cell
 * (groups straddling several cells), and for widths that are not a
 * multiple of four. */
static void test_grid_matches_rows(void **state)
{
    (void)state;
    enum { W = 301, H = 7 };
    static float grid[H * (W + 5)], row[W], scratch[W];
    const size_t stride = W + 5;
    for (int kind = 0; kind < 3; kind++)
        for (int periodic = 0; periodic < 2; periodic++)
            for (int basis = 0; basis < 2; basis++) {
                if (periodic && basis)
                    continue;
                geo_fbm_options o = geo_fbm_options_default();
                o.kind = (geo_fbm_kind)kind;
                o.basis = (geo_noise_basis)basis;
                o.octaves = 9; /* the finest octave has about 3 cells per sample */
                o.period = periodic ? 3u : 0u;
                const float x0 = periodic ? 0.0f : -2.7f, dx = 3.0f / 301.0f, y0 = 0.35f, dy = 0.041f;
                memset(grid, 0xFF, sizeof grid);
                assert_geo_ok(geo_fbm2_grid(NULL, x0, dx, y0, dy, W, H, &o, 17, grid, stride));
                for (uint32_t j = 0; j < H; j++) {
                    const float y = y0 + (float)j * dy;
                    assert_geo_ok(geo_fbm2_row(x0, dx, y, W, &o, 17, row, scratch));
                    assert_memory_equal(grid + j * stride, row, sizeof row);
                    assert_true(grid[j * stride] == geo_fbm2(x0, y, &o, 17));
                }
            }
    /* Plain Perlin noise (one octave) through the grid equals the point function. */
    geo_fbm_options one = geo_fbm_options_default();
    one.octaves = 1;
    one.no_octave_offsets = true;
    assert_geo_ok(geo_fbm2_grid(NULL, 0.5f, 0.0625f, 3.25f, 0.5f, W, 2, &one, 1, grid, W));
    for (uint32_t j = 0; j < 2; j++)
        for (uint32_t i = 0; i < W; i++)
            assert_true(grid[j * W + i] == geo_perlin2(0.5f + (float)i * 0.0625f, 3.25f + (float)j * 0.5f, 1));
    assert_int_equal(geo_fbm2_grid(NULL, 0.0f, 0.1f, 0.0f, 0.1f, W, 1, &one, 1, grid, W - 1),
                     GEO_ERR_INVALID_ARGUMENT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ranges),     cmocka_unit_test(test_lattice_and_rows), cmocka_unit_test(test_periodic),
        cmocka_unit_test(test_pinning),    cmocka_unit_test(test_continuity),       cmocka_unit_test(test_seeds),
        cmocka_unit_test(test_grid_matches_rows),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
