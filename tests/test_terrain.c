/* Heightfield generators: fixed hashes, spectral slopes, seamless tiling,
 * size limits, erosion, meshes and the geomipmapping LOD mesh (crack-free,
 * error within bound). Determinism across optimisation levels is
 * tests/terrain_bits.c. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/noise.h"
#include "geo/raster.h"
#include "geo/terrain.h"

static uint64_t fnv1a(const void *data, size_t size)
{
    const unsigned char *p = data;
    uint64_t h = 0xCBF29CE484222325ull;
    for (size_t i = 0; i < size; i++)
        h = (h ^ p[i]) * 0x100000001B3ull;
    return h;
}

static geo_heightfield *field(uint32_t w, uint32_t h)
{
    geo_heightfield *f;
    assert_geo_ok(geo_heightfield_create(NULL, w, h, 0, &f));
    return f;
}

/* Fixed hashes: the bits must not change between builds or machines. They
 * were produced by this code on x86-64 (and agree with the -O0 copy that
 * tests/terrain_bits.c compares with the library). */
static void test_known_hashes(void **state)
{
    (void)state;
    float row[512];
    geo_perlin2_row(0.5f, 0.0625f, 3.25f, 512, 0, 0, 1, row);
    uint64_t h_perlin = fnv1a(row, sizeof row);
    geo_heightfield *f = field(129, 129);
    assert_geo_ok(geo_terrain_diamond_square(f, 4.0f, false, 1));
    uint64_t h_ds = fnv1a(f->data, (size_t)129 * 129 * 4);
    geo_heightfield_destroy(f);
    if (h_perlin != 0x90c2dd5cd8a5de07ull || h_ds != 0x4d4d3ede3aadc841ull)
        fail_msg("hashes changed: perlin %016llx diamond-square %016llx", (unsigned long long)h_perlin,
                 (unsigned long long)h_ds);
}

/* Independent check of the slope estimator: a field summed directly from
 * cosines whose amplitudes follow |f|^(-beta/2) exactly (no FFT involved). */
static void test_slope_estimator(void **state)
{
    (void)state;
#if !defined(GEO_HAVE_FFTW)
    skip();
#else
    const uint32_t n = 64;
    const double beta = 2.5;
    geo_heightfield *f = field(n, n);
    double *acc = calloc((size_t)n * n, sizeof(double));
    assert_non_null(acc);
    for (int ky = -(int)n / 2 + 1; ky < (int)n / 2; ky++)
        for (int kx = 0; kx < (int)n / 2; kx++) {
            if (kx == 0 && ky <= 0)
                continue;
            double r = sqrt((double)kx * kx + (double)ky * ky), amp = pow(r, -beta / 2.0);
            double phase = 6.283185307179586 * ((kx * 7919 + (ky + 64) * 104729) % 1000) / 1000.0;
            for (uint32_t y = 0; y < n; y++)
                for (uint32_t x = 0; x < n; x++)
                    acc[(size_t)y * n + x] += amp * cos(6.283185307179586 * (kx * (double)x + ky * (double)y) / n + phase);
        }
    for (size_t i = 0; i < (size_t)n * n; i++)
        f->data[i] = (float)acc[i];
    free(acc);
    double measured;
    assert_geo_ok(geo_heightfield_spectral_slope(f, n, false, &measured));
    assert_float_equal(measured, beta, 0.01);
    geo_heightfield_destroy(f);
#endif
}

static double slope_of(geo_heightfield *f, uint32_t n, bool window)
{
    double b;
    assert_geo_ok(geo_heightfield_spectral_slope(f, n, window, &b));
    return b;
}

static void test_spectral_slopes(void **state)
{
    (void)state;
#if !defined(GEO_HAVE_FFTW)
    skip();
#else
    geo_heightfield *f = field(512, 512);
    const float betas[] = {1.5f, 2.0f, 3.0f};
    for (int k = 0; k < 3; k++) {
        assert_geo_ok(geo_terrain_fft(f, betas[k], 100 + k));
        double b = slope_of(f, 512, false);
        if (fabs(b - betas[k]) > 0.1)
            fail_msg("fft beta %g measured %g", (double)betas[k], b);
    }
    /* fBm: octave k has amplitude gain^k at frequency lacunarity^k, so
     * H = -log_L(gain) and beta = 2H + 2: gain 2^-1/2 gives beta 3. */
    geo_fbm_options o = geo_fbm_options_default();
    o.octaves = 8;
    o.gain = 0.70710678f;
    assert_geo_ok(geo_terrain_noise(f, &o, 2, true, 7));
    double b = slope_of(f, 512, false);
    if (fabs(b - 3.0) > 0.1)
        fail_msg("fbm: beta measured %g, expected 3", b);
    geo_heightfield_destroy(f);

    /* Diamond-square and square-square: the same estimator, over the same
     * fit range (1 <= |f| < n/4), within 0.1 of the requested beta = 2H + 2;
     * and the spectrum is straight, not just right on average: the fit
     * below n/16 agrees too. Two seeds each, averaged. */
    const float betas_ds[] = {2.0f, 2.4f, 3.0f, 4.0f};
    f = field(513, 513);
    for (int k = 0; k < 4; k++) {
        double full = 0.0, low = 0.0, b;
        for (uint32_t s = 0; s < 2; s++) {
            assert_geo_ok(geo_terrain_diamond_square(f, betas_ds[k], true, 30 + s));
            full += slope_of(f, 512, false) / 2.0;
            assert_geo_ok(geo_heightfield_spectral_slope_range(f, 512, false, 1.0, 32.0, &b));
            low += b / 2.0;
        }
        if (fabs(full - betas_ds[k]) > 0.1 || fabs(low - betas_ds[k]) > 0.1)
            fail_msg("diamond-square beta %g: measured %g (1 <= |f| < n/4), %g (below n/16)", (double)betas_ds[k],
                     full, low);
    }
    /* Without wrap-around the field does not tile: windowed. */
    assert_geo_ok(geo_terrain_diamond_square(f, 3.0f, false, 33));
    b = slope_of(f, 512, true);
    if (fabs(b - 3.0) > 0.1)
        fail_msg("diamond-square beta 3 without wrap: measured %g (Hann window)", b);
    geo_heightfield_destroy(f);
    f = field(512, 512);
    const float betas_ss[] = {2.0f, 2.4f, 3.0f, 4.0f, 5.0f};
    for (int k = 0; k < 5; k++) {
        double full = 0.0, low = 0.0, lowb;
        for (uint32_t s = 0; s < 2; s++) {
            assert_geo_ok(geo_terrain_square_square(f, betas_ss[k], 40 + s));
            full += slope_of(f, 512, false) / 2.0;
            assert_geo_ok(geo_heightfield_spectral_slope_range(f, 512, false, 1.0, 32.0, &lowb));
            low += lowb / 2.0;
        }
        if (fabs(full - betas_ss[k]) > 0.1 || fabs(low - betas_ss[k]) > 0.1)
            fail_msg("square-square beta %g: measured %g (1 <= |f| < n/4), %g (below n/16)", (double)betas_ss[k],
                     full, low);
    }
    geo_heightfield_destroy(f);
#endif
}

/* The square-square pyramid: sizes double from 1 x 1, the finest level is
 * the single-field generator's output, and every level is the (9, 3, 3, 1)/16
 * refinement of the one before (recomputed here) plus white noise whose
 * amplitude falls by 2^-H per level (H = (beta - 2) / 2). */
static double refinement_residual(const geo_heightfield *coarse, const geo_heightfield *fine, uint32_t x, uint32_t y)
{
    const uint32_t m = coarse->width;
    const uint32_t px = x / 2, py = y / 2;
    const uint32_t qx = (x & 1) ? (px + 1) % m : (px + m - 1) % m, qy = (y & 1) ? (py + 1) % m : (py + m - 1) % m;
    const float *c = coarse->data;
    double v = (9.0 * c[py * m + px] + 3.0 * c[py * m + qx] + 3.0 * c[qy * m + px] + c[qy * m + qx]) / 16.0;
    return (double)fine->data[(size_t)y * fine->width + x] - v;
}

static void test_square_square_pyramid(void **state)
{
    (void)state;
    const uint32_t n = 256;
    const float beta = 3.0f;
    geo_terrain_pyramid *py;
    assert_geo_ok(geo_terrain_square_square_pyramid(NULL, n, beta, 40, 0, &py));
    assert_int_equal(py->levels, 9);
    for (uint32_t k = 0; k < py->levels; k++) {
        assert_int_equal(py->level[k]->width, 1u << k);
        assert_int_equal(py->level[k]->height, 1u << k);
    }
    geo_heightfield *f = field(n, n);
    assert_geo_ok(geo_terrain_square_square(f, beta, 40));
    assert_memory_equal(f->data, py->level[py->levels - 1]->data, (size_t)n * n * sizeof(float));
    geo_heightfield_destroy(f);

    double rms[9] = {0};
    for (uint32_t k = 1; k < py->levels; k++) {
        const geo_heightfield *coarse = py->level[k - 1], *fine = py->level[k];
        const uint32_t m = fine->width;
        double sum = 0.0, sum2 = 0.0, lag = 0.0, peak = 0.0;
        for (uint32_t y = 0; y < m; y++)
            for (uint32_t x = 0; x < m; x++) {
                double r = refinement_residual(coarse, fine, x, y);
                sum += r;
                sum2 += r * r;
                lag += r * refinement_residual(coarse, fine, (x + 1) % m, y);
                peak = fmax(peak, fabs(r));
            }
        const double count = (double)m * m;
        rms[k] = sqrt(sum2 / count);
        if (k >= 5) {
            /* White: no correlation between neighbours' noise, zero mean. */
            assert_true(fabs(lag / sum2) < 0.1);
            assert_true(fabs(sum / count) < 0.1 * rms[k]);
            /* Uniform noise: peak / rms = sqrt(3). */
            assert_true(peak <= sqrt(3.0) * rms[k] * 1.05 && peak >= sqrt(3.0) * rms[k] * 0.9);
        }
    }
    /* Amplitude 2^-H per level below the two calibrated finest levels... */
    for (uint32_t k = 4; k + 2 < py->levels; k++)
        assert_float_equal(rms[k] / rms[k - 1], 0.70710678, 0.1);
    /* ... which carry less noise than that rule (the spectrum's top octaves
     * would otherwise be too strong). */
    assert_true(rms[8] < 0.5 * 0.70710678 * rms[7]);
    geo_terrain_pyramid_destroy(py);

    /* Sizes and limits are checked before anything is allocated. */
    assert_int_equal(geo_terrain_square_square_pyramid(NULL, 100, beta, 1, 0, &py), GEO_ERR_INVALID_ARGUMENT);
    assert_null(py);
    assert_int_equal(geo_terrain_square_square_pyramid(NULL, 256, 1.5f, 1, 0, &py), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(geo_terrain_square_square_pyramid(NULL, 8192, beta, 1, 64u << 20, &py), GEO_ERR_LIMIT);
    assert_null(py);
}

/* Mean |difference| across the wrap-around seam (last column to first, last
 * row to first) divided by the mean |difference| between interior
 * neighbours: about 1 for a field that tiles. The period must be even. */
static double seam_ratio(const geo_heightfield *f, uint32_t period)
{
    double seam = 0.0, inner = 0.0;
    uint64_t ns = 0, ni = 0;
    const uint32_t w = f->width;
    for (uint32_t y = 0; y < period; y++) {
        const float *row = f->data + (size_t)y * w;
        seam += fabs((double)row[period - 1] - row[0]);
        ns++;
        /* Interior pairs of the seam's parity (odd x, even x + 1): a pyramid
         * level refined without noise has different differences within
         * and across its parents' 2 x 2 blocks, and the seam is across. */
        for (uint32_t x = 1; x + 1 < period; x += 2) {
            inner += fabs((double)row[x + 1] - row[x]);
            ni++;
        }
    }
    for (uint32_t x = 0; x < period; x++) {
        seam += fabs((double)f->data[(size_t)(period - 1) * w + x] - f->data[x]);
        ns++;
    }
    return (seam / ns) / (inner / ni);
}

static void test_tiling(void **state)
{
    (void)state;
    geo_heightfield *f = field(256, 256);
#if defined(GEO_HAVE_FFTW)
    assert_geo_ok(geo_terrain_fft(f, 2.0f, 3));
    double r = seam_ratio(f, 256);
    assert_true(r > 0.8 && r < 1.25);
#endif
    geo_fbm_options o = geo_fbm_options_default();
    assert_geo_ok(geo_terrain_noise(f, &o, 4, true, 3));
    double periodic = seam_ratio(f, 256);
    assert_true(periodic > 0.8 && periodic < 1.25);
    assert_geo_ok(geo_terrain_noise(f, &o, 4, false, 3));
    double plain = seam_ratio(f, 256);
    assert_true(plain > 5.0); /* the check does see a seam when there is one */
    assert_geo_ok(geo_terrain_square_square(f, 4.0f, 3));
    double ss = seam_ratio(f, 256);
    assert_true(ss > 0.8 && ss < 1.25);
    geo_heightfield_destroy(f);
    f = field(257, 257);
    assert_geo_ok(geo_terrain_diamond_square(f, 4.0f, true, 3));
    /* Wrapped diamond-square repeats its first row and column: period 256. */
    for (uint32_t i = 0; i < 257; i++) {
        assert_true(f->data[i] == f->data[(size_t)256 * 257 + i]);
        assert_true(f->data[(size_t)i * 257] == f->data[(size_t)i * 257 + 256]);
    }
    double ds = seam_ratio(f, 256);
    assert_true(ds > 0.8 && ds < 1.25);
    geo_heightfield_destroy(f);
}

static void test_noise_terrain_pinning(void **state)
{
    (void)state;
    /* 512 wide at 2 cells across: the base lattice falls every 256 samples. */
    geo_heightfield *f = field(513, 513);
    geo_fbm_options o = geo_fbm_options_default();
    assert_geo_ok(geo_terrain_noise(f, &o, 2.0f * 513.0f / 512.0f, false, 5));
    o.no_octave_offsets = true;
    int zeros = 0;
    for (uint32_t y = 0; y <= 512; y += 256)
        for (uint32_t x = 0; x <= 512; x += 256)
            zeros += f->data[(size_t)y * 513 + x] == 0.0f;
    assert_int_equal(zeros, 0);
    geo_heightfield_destroy(f);
    f = field(512, 512);
    assert_geo_ok(geo_terrain_noise(f, &o, 2.0f, false, 5));
    for (uint32_t y = 0; y < 512; y += 256)
        for (uint32_t x = 0; x < 512; x += 256)
            assert_true(f->data[(size_t)y * 512 + x] == 0.0f);
    geo_heightfield_destroy(f);
}

static void test_sizes_and_limits(void **state)
{
    (void)state;
    geo_heightfield *f;
    assert_int_equal(geo_heightfield_create(NULL, 65537, 65537, 0, &f), GEO_ERR_LIMIT);
    assert_null(f);
    assert_int_equal(geo_heightfield_create(NULL, 1024, 1024, 1u << 20, &f), GEO_ERR_LIMIT);
    assert_int_equal(geo_heightfield_create(NULL, 70000, 1, 0, &f), GEO_ERR_LIMIT);
    geo_terrain_options o = geo_terrain_options_default();
    o.method = GEO_TERRAIN_DIAMOND_SQUARE;
    o.size = 1000;
    geo_terrain_stats st;
    assert_geo_ok(geo_terrain_generate(&o, &f, &st));
    assert_int_equal(f->width, 1025);
    assert_true(st.size_rounded);
    assert_non_null(strstr(st.warning, "1025"));
    geo_heightfield_destroy(f);
    o.reject_bad_size = true;
    assert_int_equal(geo_terrain_generate(&o, &f, &st), GEO_ERR_INVALID_ARGUMENT);
    o.reject_bad_size = false;
    o.size = 40000;
    o.memory_limit = 64u << 20;
    assert_int_equal(geo_terrain_generate(&o, &f, &st), GEO_ERR_LIMIT);
    assert_non_null(strstr(geo_last_error(), "limit"));
    f = field(100, 100);
    assert_int_equal(geo_terrain_diamond_square(f, 4.0f, false, 1), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(geo_terrain_square_square(f, 4.0f, 1), GEO_ERR_INVALID_ARGUMENT);
    geo_heightfield_destroy(f);
    f = field(3, 3);
    assert_int_equal(geo_terrain_diamond_square(f, -1.0f, false, 1), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(geo_terrain_fft(f, 2.0f, 1), geo_terrain_fft(f, 2.0f, 1) == GEO_ERR_UNSUPPORTED
                                                       ? GEO_ERR_UNSUPPORTED : GEO_ERR_INVALID_ARGUMENT);
    geo_heightfield_destroy(f);
    float p[100];
    assert_int_equal(geo_terrain_midpoint_1d(p, 100, 0.5f, 1), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(geo_terrain_midpoint_1d(p, 65, NAN, 1), GEO_ERR_INVALID_ARGUMENT);
    assert_geo_ok(geo_terrain_midpoint_1d(p, 65, 0.5f, 1));
    assert_true(p[0] == 0.0f && p[64] == 0.0f);
}

static void test_erosion(void **state)
{
    (void)state;
    geo_heightfield *f = field(129, 129);
    assert_geo_ok(geo_terrain_diamond_square(f, 3.2f, false, 5));
    double before = 0.0, after = 0.0, slope_before = 0.0, slope_after = 0.0;
    for (size_t i = 0; i < 129u * 129u; i++)
        before += f->data[i];
    for (size_t i = 0; i + 1 < 129u * 129u; i++)
        slope_before = fmax(slope_before, fabs((double)f->data[i + 1] - f->data[i]) * ((i + 1) % 129 != 0));
    geo_thermal_options th = {100, 0.005f, 0.5f};
    assert_geo_ok(geo_terrain_erode_thermal(f, &th));
    for (size_t i = 0; i < 129u * 129u; i++)
        after += f->data[i];
    for (size_t i = 0; i + 1 < 129u * 129u; i++)
        slope_after = fmax(slope_after, fabs((double)f->data[i + 1] - f->data[i]) * ((i + 1) % 129 != 0));
    assert_float_equal(after, before, 1e-3 * fabs(before) + 1e-3);
    assert_true(slope_after < 0.7 * slope_before);
    geo_heightfield *g = field(129, 129);
    memcpy(g->data, f->data, 129u * 129u * 4);
    geo_hydraulic_options hy;
    memset(&hy, 0, sizeof hy);
    hy.seed = 2;
    assert_geo_ok(geo_terrain_erode_hydraulic(f, &hy));
    double changed = 0.0;
    for (size_t i = 0; i < 129u * 129u; i++) {
        assert_true(isfinite(f->data[i]));
        changed += fabs((double)f->data[i] - g->data[i]);
    }
    assert_true(changed > 1e-3);
    geo_heightfield_destroy(f);
    geo_heightfield_destroy(g);
}

static void test_grid_mesh(void **state)
{
    (void)state;
    geo_heightfield *f = field(17, 9);
    for (uint32_t i = 0; i < 17 * 9; i++)
        f->data[i] = 0.25f * (float)(i % 17);
    geo_mesh *m;
    geo_terrain_mesh_options mo = {.cell_size = 2.0f, .height_scale = 1.0f};
    assert_geo_ok(geo_heightfield_to_mesh(f, &mo, &m));
    assert_int_equal(m->vertex_count, 17 * 9);
    assert_int_equal(m->face_count, 2 * 16 * 8);
    assert_non_null(m->normals);
    assert_non_null(m->uvs);
    /* A plane rising 0.25 per 2 units along x: area = 32 * 16 * sqrt(1 + 1/64). */
    assert_float_equal(geo_mesh_area(m), 32.0 * 16.0 * sqrt(1.0 + 1.0 / 64.0), 1e-3);
    float fn[3 * 256];
    for (uint32_t t = 0; t < m->face_count; t++) {
        const uint32_t *c = geo_mesh_face(m, t);
        const float *a = m->positions + 3 * c[0], *b = m->positions + 3 * c[1], *d = m->positions + 3 * c[2];
        float ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2], vx = d[0] - a[0], vy = d[1] - a[1], vz = d[2] - a[2];
        fn[3 * t + 1] = uz * vx - ux * vz;
        (void)uy;
        (void)vy;
        assert_true(fn[3 * t + 1] > 0.0f); /* every triangle faces up */
    }
    for (uint32_t v = 0; v < m->vertex_count; v++)
        assert_true(m->normals[3 * v + 1] > 0.99f * 0.9923f);
    geo_mesh_destroy(m);
    geo_heightfield_destroy(f);
}

/* ---- geomipmapping ------------------------------------------------------- */

typedef struct edge_entry {
    uint64_t key;
    uint32_t uses;
} edge_entry;

static int edge_cmp(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static void test_lod_mesh(void **state)
{
    (void)state;
    const uint32_t n = 257;
    geo_heightfield *f = field(n, n);
    assert_geo_ok(geo_terrain_diamond_square(f, 4.0f, false, 9));
    geo_terrain_lod_options o;
    memset(&o, 0, sizeof o);
    o.eye[0] = 10.0f;
    o.eye[1] = 30.0f;
    o.eye[2] = 20.0f;
    o.patch_size = 17;
    o.pixel_error = 6.0f;
    o.mesh.cell_size = 1.0f;
    o.mesh.height_scale = 10.0f;
    geo_mesh *m;
    geo_terrain_lod_stats st;
    uint8_t levels[256];
    float allowed[256];
    assert_geo_ok(geo_terrain_lod_mesh(f, &o, &m, &st, levels, allowed));
    assert_int_equal(st.patches, 256);
    assert_int_equal(st.levels, 4);
    int used = 0;
    for (int l = 0; l < 4; l++)
        used += st.level_histogram[l] > 0;
    assert_true(used >= 3); /* the test exercises several levels and their seams */
    assert_true(st.triangles < st.full_triangles / 2);
    /* Neighbouring patches differ by at most one level. */
    for (int j = 0; j < 16; j++)
        for (int i = 0; i < 16; i++) {
            if (i + 1 < 16)
                assert_true(abs(levels[j * 16 + i] - levels[j * 16 + i + 1]) <= 1);
            if (j + 1 < 16)
                assert_true(abs(levels[j * 16 + i] - levels[(j + 1) * 16 + i]) <= 1);
        }

    /* No cracks: every edge used by one face lies on the terrain's border,
     * no edge is used by more than two faces (a T-junction leaves the long
     * edge and the two short ones each used once). */
    size_t ne = (size_t)m->face_count * 3;
    uint64_t *edges = malloc(ne * sizeof *edges);
    assert_non_null(edges);
    for (uint32_t t = 0; t < m->face_count; t++) {
        const uint32_t *c = geo_mesh_face(m, t);
        for (int k = 0; k < 3; k++) {
            uint32_t a = c[k], b = c[(k + 1) % 3];
            edges[(size_t)t * 3 + k] = a < b ? (uint64_t)a << 32 | b : (uint64_t)b << 32 | a;
        }
    }
    qsort(edges, ne, sizeof *edges, edge_cmp);
    uint64_t interior_boundary = 0, overused = 0, border = 0;
    for (size_t i = 0; i < ne;) {
        size_t j = i;
        while (j < ne && edges[j] == edges[i])
            j++;
        if (j - i > 2)
            overused++;
        if (j - i == 1) {
            uint32_t a = (uint32_t)(edges[i] >> 32), b = (uint32_t)edges[i];
            const float *pa = m->positions + 3 * a, *pb = m->positions + 3 * b;
            float lim = (float)(n - 1);
            bool on_border = (pa[0] == 0 && pb[0] == 0) || (pa[0] == lim && pb[0] == lim) ||
                             (pa[2] == 0 && pb[2] == 0) || (pa[2] == lim && pb[2] == lim);
            if (on_border)
                border++;
            else
                interior_boundary++;
        }
        i = j;
    }
    free(edges);
    assert_int_equal(interior_boundary, 0);
    assert_int_equal(overused, 0);
    assert_true(border > 0);
    /* The mesh module's own topology report agrees. */
    geo_mesh_report report;
    assert_geo_ok(geo_mesh_validate(m, &report));
    assert_int_equal(report.boundary_edges, border);
    assert_int_equal(report.nonmanifold_edges, 0);
    assert_true(report.oriented && report.manifold);
    assert_int_equal(report.components, 1);

    /* The triangles cover the terrain exactly once and no full-grid sample
     * is further from the LOD surface than its patch was allowed. */
    double area = 0.0;
    float worst_ratio = 0.0f;
    for (uint32_t t = 0; t < m->face_count; t++) {
        const uint32_t *c = geo_mesh_face(m, t);
        const float *p[3] = {m->positions + 3 * c[0], m->positions + 3 * c[1], m->positions + 3 * c[2]};
        double ax = p[0][0], az = p[0][2], bx = p[1][0], bz = p[1][2], cx = p[2][0], cz = p[2][2];
        double d = (bx - ax) * (cz - az) - (bz - az) * (cx - ax);
        area += fabs(d) / 2.0;
        int pi = (int)((ax + bx + cx) / 3.0 / 16.0), pj = (int)((az + bz + cz) / 3.0 / 16.0);
        float bound = allowed[pj * 16 + pi];
        int x0 = (int)fmin(ax, fmin(bx, cx)), x1 = (int)fmax(ax, fmax(bx, cx));
        int z0 = (int)fmin(az, fmin(bz, cz)), z1 = (int)fmax(az, fmax(bz, cz));
        for (int z = z0; z <= z1; z++)
            for (int x = x0; x <= x1; x++) {
                double l1 = ((x - ax) * (cz - az) - (z - az) * (cx - ax)) / d;
                double l2 = ((bx - ax) * (z - az) - (bz - az) * (x - ax)) / d;
                if (l1 < -1e-9 || l2 < -1e-9 || l1 + l2 > 1 + 1e-9)
                    continue;
                double interp = p[0][1] + (p[1][1] - p[0][1]) * l1 + (p[2][1] - p[0][1]) * l2;
                double e = fabs(f->data[(size_t)z * n + x] * 10.0 - interp);
                if (e > bound + 1e-4)
                    fail_msg("sample (%d, %d): error %g over the allowed %g", x, z, e, (double)bound);
                if (bound > 0)
                    worst_ratio = fmaxf(worst_ratio, (float)(e / bound));
            }
    }
    assert_float_equal(area, (double)(n - 1) * (n - 1), 1e-6);
    assert_true(worst_ratio > 0.2f); /* the bound is used, not vacuous */
    geo_mesh_destroy(m);
    geo_heightfield_destroy(f);
}

static void test_png_roundtrip(void **state)
{
    (void)state;
    float v[6 * 5];
    for (int i = 0; i < 30; i++)
        v[i] = (float)i / 29.0f;
    geo_image *im;
    assert_geo_ok(geo_image_from_floats(v, 6, 5, 0.0f, 1.0f, GEO_PIXEL_U16, &im));
    char path[512];
    const char *names[] = {"terrain16.png", "terrain16.pgm"};
    for (int k = 0; k < 2; k++) {
        test_tmp_path(names[k], path, sizeof path);
#if !defined(GEO_HAVE_PNG)
        if (k == 0)
            continue;
#endif
        assert_geo_ok(geo_image_write(path, im, GEO_IMAGE_AUTO));
        geo_image *back;
        assert_geo_ok(geo_image_read(path, 0, &back));
        assert_int_equal(back->width, 6);
        assert_int_equal(back->height, 5);
        assert_int_equal(back->type, GEO_PIXEL_U16);
        for (uint32_t y = 0; y < 5; y++)
            assert_memory_equal(geo_image_row(back, y), geo_image_row(im, y), 12);
        assert_int_equal(((uint16_t *)geo_image_row(back, 4))[5], 65535);
        geo_image_destroy(back);
    }
    geo_image_destroy(im);
    assert_geo_ok(geo_image_from_floats(v, 6, 5, 0.0f, 1.0f, GEO_PIXEL_F32, &im));
    test_tmp_path("terrain.pfm", path, sizeof path);
    assert_geo_ok(geo_image_write(path, im, GEO_IMAGE_AUTO));
    geo_image *back;
    assert_geo_ok(geo_image_read(path, 0, &back));
    for (uint32_t y = 0; y < 5; y++)
        assert_memory_equal(geo_image_row(back, y), geo_image_row(im, y), 24);
    geo_image_destroy(back);
    test_tmp_path("terrain.r32", path, sizeof path);
    assert_geo_ok(geo_image_write(path, im, GEO_IMAGE_AUTO));
    test_tmp_path("terrain.r16", path, sizeof path);
    assert_int_equal(geo_image_write(path, im, GEO_IMAGE_AUTO), GEO_ERR_INVALID_ARGUMENT);
    test_tmp_path("terrain.png", path, sizeof path);
    assert_int_not_equal(geo_image_write(path, im, GEO_IMAGE_AUTO), GEO_OK);
    geo_image_destroy(im);
}

/* Names and values agree both ways; an unknown name lists the valid ones. */
static void test_method_names(void **state)
{
    (void)state;
    for (int v = GEO_TERRAIN_FFT; v <= GEO_TERRAIN_TURBULENCE; v++) {
        geo_terrain_method back = GEO_TERRAIN_FFT;
        assert_int_equal(geo_terrain_method_from_name(geo_terrain_method_name((geo_terrain_method)v), &back), GEO_OK);
        assert_int_equal(back, v);
    }
    geo_terrain_method m = GEO_TERRAIN_FBM;
    assert_int_equal(geo_terrain_method_from_name("plasma", &m), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(m, GEO_TERRAIN_FBM);
    assert_non_null(strstr(geo_last_error(), "unknown method 'plasma' (expected fft, diamond-square,"));
    assert_non_null(strstr(geo_last_error(), "ridged or turbulence)"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_known_hashes),
        cmocka_unit_test(test_slope_estimator),
        cmocka_unit_test(test_method_names),
        cmocka_unit_test(test_spectral_slopes),
        cmocka_unit_test(test_square_square_pyramid),
        cmocka_unit_test(test_tiling),
        cmocka_unit_test(test_noise_terrain_pinning),
        cmocka_unit_test(test_sizes_and_limits),
        cmocka_unit_test(test_erosion),
        cmocka_unit_test(test_grid_mesh),
        cmocka_unit_test(test_lod_mesh),
        cmocka_unit_test(test_png_roundtrip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
