/* Heightfields: fractal and spectral generators (§9.2, §9.6), erosion,
 * heightfield -> mesh and geomipmapping (§13.10).
 *
 * Determinism: random numbers come from a counter-based hash of (seed,
 * sample index); the generators use +, -, *, /, sqrt, floor and their own
 * exp2/log2 (no libm transcendental functions, whose last bits differ
 * between C libraries); FMA contraction is off for the whole build.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/terrain.h"
#include "internal/alloc.h"
#include "internal/enum_names.h"
#include "internal/error.h"
#include "internal/noise_grid.h"
#include "internal/thread_pool.h"

#if defined(GEO_HAVE_FFTW)
#include <fftw3.h>
#include <pthread.h>
#endif

/* ---- random numbers and exact-everywhere math ---------------------------- */

static inline uint64_t splitmix64(uint64_t z)
{
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* A counter-based stream: key = splitmix64(seed, stream), then a cheap
 * two-multiply mix of (key + index) per draw — independent per sample, so
 * the order of evaluation never matters. */
static inline uint64_t stream_key(uint32_t seed, uint32_t stream)
{
    return splitmix64(((uint64_t)seed << 32) ^ stream);
}

static inline uint64_t draw(uint64_t key, uint64_t index)
{
    uint64_t h = key + index * 0x9E3779B97F4A7C15ull;
    h ^= h >> 32;
    h *= 0xD6E8FEB86659FD93ull;
    h ^= h >> 32;
    h *= 0xD6E8FEB86659FD93ull;
    h ^= h >> 32;
    return h;
}

/* Uniform in [-1, 1). */
static inline float uniform_signed(uint64_t h)
{
    return (float)(int32_t)(uint32_t)(h >> 32) * (1.0f / 2147483648.0f);
}

/* 2^x for |x| < 1000, from a Taylor series on [-1/2, 1/2] and an exact ldexp. */
static double exp2_det(double x)
{
    double k = floor(x + 0.5), f = (x - k) * 0.69314718055994530942;
    double sum = 1.0, term = 1.0;
    for (int i = 1; i <= 14; i++) {
        term = term * f / (double)i;
        sum += term;
    }
    return ldexp(sum, (int)k);
}

/* log2(x) for finite x > 0, from an exact frexp and the atanh series. */
static double log2_det(double x)
{
    int e;
    double m = frexp(x, &e);
    if (m < 0.70710678118654752440) {
        m *= 2.0;
        e--;
    }
    double z = (m - 1.0) / (m + 1.0), z2 = z * z, p = z, s = 0.0;
    for (int k = 0; k < 14; k++) {
        s += p / (double)(2 * k + 1);
        p *= z2;
    }
    return (double)e + 2.0 * s * 1.44269504088896340736;
}

static double pow_det(double x, double y)
{
    return exp2_det(y * log2_det(x));
}

/* ---- heightfield storage ------------------------------------------------ */

/* Extra floats beyond width * height, so the FFT can run in place (its
 * padded rows need width + 2 floats) without a second 64 MiB buffer. */
static uint64_t field_floats(uint32_t width, uint32_t height)
{
    return (uint64_t)width * height + 2ull * height + 16;
}

static uint64_t resolve_limit(uint64_t limit)
{
    return limit ? limit : GEO_TERRAIN_MEMORY_LIMIT_DEFAULT;
}

/* "what" names the request: "heightfield: a 65537x65537 field". */
static geo_status check_bytes(uint64_t bytes, uint64_t limit, const char *what)
{
    return geo_check_memory(bytes, resolve_limit(limit), "%s", what);
}

geo_status geo_heightfield_create(const geo_allocator *allocator, uint32_t width, uint32_t height,
                                  uint64_t memory_limit, geo_heightfield **out)
{
    *out = NULL;
    if (width < 1 || height < 1)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "heightfield: size %ux%u is empty", width, height);
    if (width > GEO_TERRAIN_MAX_SIZE || height > GEO_TERRAIN_MAX_SIZE)
        return geo_fail(GEO_ERR_LIMIT, "heightfield: size %ux%u exceeds %u", width, height, GEO_TERRAIN_MAX_SIZE);
    uint64_t bytes = field_floats(width, height) * sizeof(float) + 64;
    char what[96];
    snprintf(what, sizeof what, "heightfield: a %ux%u field", width, height);
    geo_status s = check_bytes(bytes, memory_limit, what);
    if (s)
        return s;
    geo_heightfield *f = geo_alloc(allocator, sizeof *f);
    if (!f)
        return geo_fail_oom();
    /* 64-byte aligned so FFTW may use its widest codelets in place. */
    char *block = geo_alloc(allocator, (size_t)bytes);
    if (!block) {
        geo_free(allocator, f, sizeof *f);
        return geo_fail_oom();
    }
    size_t shift = (64 - ((uintptr_t)block & 63)) & 63;
    f->width = width;
    f->height = height;
    f->data = (float *)(void *)(block + shift);
    f->allocator = allocator;
    f->block = block;
    f->block_bytes = (size_t)bytes;
    memset(f->data, 0, (size_t)width * height * sizeof(float));
    *out = f;
    return GEO_OK;
}

void geo_heightfield_destroy(geo_heightfield *f)
{
    if (!f)
        return;
    geo_free(f->allocator, f->block, f->block_bytes);
    geo_free(f->allocator, f, sizeof *f);
}

void geo_heightfield_summarize(const geo_heightfield *f, geo_heightfield_summary *out)
{
    size_t n = (size_t)f->width * f->height;
    float lo = f->data[0], hi = f->data[0];
    double sum = 0.0;
    for (uint32_t y = 0; y < f->height; y++) {
        const float *row = f->data + (size_t)y * f->width;
        double rs = 0.0;
        for (uint32_t x = 0; x < f->width; x++) {
            float v = row[x];
            lo = v < lo ? v : lo;
            hi = v > hi ? v : hi;
            rs += v;
        }
        sum += rs;
    }
    out->min = lo;
    out->max = hi;
    out->mean = sum / (double)n;
}

void geo_heightfield_normalize(geo_heightfield *f, float lo, float hi)
{
    geo_heightfield_summary s;
    geo_heightfield_summarize(f, &s);
    size_t n = (size_t)f->width * f->height;
    float range = s.max - s.min;
    float scale = range > 0.0f ? (hi - lo) / range : 0.0f;
    for (size_t i = 0; i < n; i++) {
        float v = lo + (f->data[i] - s.min) * scale;
        f->data[i] = v < lo ? lo : v > hi ? hi : v;
    }
}

static bool is_pow2(uint32_t n)
{
    return n && !(n & (n - 1));
}

/* ---- 1D midpoint displacement ------------------------------------------- */

geo_status geo_terrain_midpoint_1d(float *out, uint32_t count, float roughness, uint32_t seed)
{
    if (count < 2 || !is_pow2(count - 1))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "midpoint: %u samples is not 2^n + 1", count);
    if (roughness == 0.0f)
        roughness = 0.5f;
    if (!(roughness > 0.0f && roughness <= 1.0f))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "midpoint: roughness %g outside (0, 1]", (double)roughness);
    uint64_t key = stream_key(seed, 0x4D504431u);
    float factor = (float)exp2_det(-(double)roughness); /* offsets shrink by 2^-H per halving */
    float amplitude = 1.0f;
    out[0] = out[count - 1] = 0.0f;
    for (uint32_t step = count - 1; step > 1; step /= 2) {
        uint32_t half = step / 2;
        for (uint32_t i = half; i < count; i += step)
            out[i] = 0.5f * (out[i - half] + out[i + half]) + amplitude * uniform_signed(draw(key, i));
        amplitude *= factor;
    }
    return GEO_OK;
}

/* ---- diamond-square ----------------------------------------------------- */

static geo_status check_ds_field(const geo_heightfield *f, const char *what)
{
    if (f->width != f->height || f->width < 3 || !is_pow2(f->width - 1))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: size %ux%u is not (2^n + 1)^2", what, f->width, f->height);
    return GEO_OK;
}

/* Calibrated offsets of the two finest levels (§9.2's 1/sqrt(2) per phase
 * holds for all coarser ones).
 *
 * Offsets scaled by spacing^H make a cascade whose power spectrum falls as
 * 1/|f|^(2H + 2) only where every frequency has finer levels below it: the
 * last level's offsets are white noise that no later interpolation (or
 * filter) smooths, and the level before is smoothed once, so the top two
 * octaves carry too much power and a fit up to n/4 comes out 0.15-0.3 low.
 * The cascade is linear in its offsets, so its expected spectrum is
 * P(f) = sum_k sigma_k^2 T_k(f), with T_k the spectrum that unit offsets at
 * level k alone produce (measured once on 512^2 fields, 16 seeds, binned as
 * geo_heightfield_spectral_slope bins). For each target beta the factors
 * below scale sigma of the finest level (last) and the one before (second)
 * so that log P is a straight line of slope -beta over 1 <= |f| < n/4 in
 * that model. The T_k are self-similar from the finest level down, so the
 * same factors hold for every size. Tabulated every 0.25 from beta = 2,
 * linearly interpolated. */
typedef struct level_calibration {
    float last, second;
} level_calibration;

static const level_calibration ds_calibration[] = {
    {0.860f, 1.030f}, {0.800f, 1.015f}, {0.745f, 1.000f}, {0.695f, 0.985f}, {0.645f, 0.970f}, {0.590f, 0.955f},
    {0.525f, 0.940f}, {0.450f, 0.920f}, {0.335f, 0.895f}, {0.000f, 0.860f}, {0.000f, 0.750f}};
/* Square-square's (9, 3, 3, 1)/16 filter smooths more than diamond-square's
 * interpolation, so from beta 3.5 on its finest level needs no noise at all. */
static const level_calibration ss_calibration[] = {
    {0.720f, 1.040f}, {0.645f, 1.025f}, {0.565f, 1.015f}, {0.475f, 1.005f}, {0.340f, 1.000f}, {0.050f, 0.995f},
    {0.000f, 0.960f}, {0.000f, 0.935f}, {0.000f, 0.915f}, {0.000f, 0.895f}, {0.000f, 0.880f}, {0.000f, 0.870f},
    {0.000f, 0.860f}, {0.000f, 0.850f}, {0.000f, 0.845f}, {0.000f, 0.845f}, {0.000f, 0.840f}};
#define DS_BETA_MAX 4.5f
#define SS_BETA_MAX 6.0f

static level_calibration calibration_at(const level_calibration *table, size_t entries, float beta)
{
    double t = ((double)beta - 2.0) * 4.0;
    size_t i = (size_t)t;
    if (i + 1 >= entries)
        return table[entries - 1];
    double w = t - (double)i;
    level_calibration c;
    c.last = (float)(table[i].last + w * (table[i + 1].last - table[i].last));
    c.second = (float)(table[i].second + w * (table[i + 1].second - table[i].second));
    return c;
}

static geo_status resolve_fractal_beta(float *beta, float max, const char *what)
{
    if (*beta == 0.0f)
        *beta = 4.0f;
    if (!(*beta >= 2.0f && *beta <= max))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: beta %g outside [2, %g]", what, (double)*beta, (double)max);
    return GEO_OK;
}

/* Diamond-square rows: within one phase every row written reads only points
 * of earlier phases (the corners, and in the square phase the diamond
 * centres), so the rows of a phase are independent and run in bands of
 * DS_BAND rows on the pool; the phases run in order. The bands are fixed by
 * the size and the level, never by the thread count. */
#define DS_BAND 16u

typedef struct ds_job {
    float *h;
    uint32_t n, m, step, half;
    bool wrap, square;
    float amplitude;
    uint64_t key;
} ds_job;

static void ds_diamond_row(const ds_job *j, uint32_t y)
{
    const uint32_t n = j->n, half = j->half, step = j->step;
    const float *up = j->h + (size_t)(y - half) * n, *down = j->h + (size_t)(y + half) * n;
    float *row = j->h + (size_t)y * n;
    const uint64_t base = (uint64_t)y * n;
    for (uint32_t x = half; x < n; x += step) {
        float avg = ((up[x - half] + up[x + half]) + (down[x - half] + down[x + half])) * 0.25f;
        row[x] = avg + j->amplitude * uniform_signed(draw(j->key, base + x));
    }
}

static void ds_square_row(const ds_job *j, uint32_t y)
{
    const uint32_t n = j->n, m = j->m, half = j->half, step = j->step;
    const bool wrap = j->wrap;
    float *h = j->h;
    const bool odd_row = (y / half) & 1;
    const uint32_t x0 = odd_row ? 0 : half;
    float *row = h + (size_t)y * n;
    const float *up = y >= half ? h + (size_t)(y - half) * n : (wrap ? h + (size_t)(m - half) * n : NULL);
    const float *down = y + half < n ? h + (size_t)(y + half) * n : (wrap ? h + (size_t)half * n : NULL);
    const uint64_t base = (uint64_t)y * n;
    for (uint32_t x = x0; x < n; x += step) {
        if (wrap && x == m)
            continue;
        float sum = 0.0f, cnt = 0.0f;
        if (x >= half) { sum += row[x - half]; cnt += 1.0f; }
        else if (wrap) { sum += row[m - half]; cnt += 1.0f; }
        if (x + half < n) { sum += row[x + half]; cnt += 1.0f; }
        else if (wrap) { sum += row[half]; cnt += 1.0f; }
        if (up) { sum += up[x]; cnt += 1.0f; }
        if (down) { sum += down[x]; cnt += 1.0f; }
        row[x] = sum / cnt + j->amplitude * uniform_signed(draw(j->key, base + x));
    }
    if (wrap && x0 == 0)
        row[m] = row[0];
}

/* Rows of a phase: the diamond phase's are half, half + step, ... < n; the
 * square phase's 0, half, 2 half, ... (< m when wrapping: the last row
 * repeats the first). */
static uint32_t ds_phase_rows(const ds_job *j)
{
    if (!j->square)
        return (j->n - j->half + j->step - 1) / j->step;
    const uint32_t end = j->wrap ? j->m : j->n;
    return (end + j->half - 1) / j->half;
}

static geo_status ds_band(void *ctx, uint64_t piece)
{
    const ds_job *j = ctx;
    const uint32_t rows = ds_phase_rows(j), r0 = (uint32_t)piece * DS_BAND;
    const uint32_t r1 = rows - r0 < DS_BAND ? rows : r0 + DS_BAND;
    for (uint32_t r = r0; r < r1; r++) {
        if (j->square)
            ds_square_row(j, r * j->half);
        else
            ds_diamond_row(j, j->half + r * j->step);
    }
    return GEO_OK;
}

static geo_status diamond_square(geo_heightfield *f, float beta, bool wrap, uint32_t seed, uint32_t threads)
{
    geo_status s = check_ds_field(f, "diamond-square");
    if (s)
        return s;
    s = resolve_fractal_beta(&beta, DS_BETA_MAX, "diamond-square");
    if (s)
        return s;
    const level_calibration cal = calibration_at(ds_calibration, sizeof ds_calibration / sizeof *ds_calibration, beta);
    const uint32_t n = f->width, m = n - 1;
    float *h = f->data;
    const uint64_t key = stream_key(seed, 0x44535152u);
    /* Offset amplitude ~ spacing^H, H = (beta - 2) / 2; the spacing shrinks
     * by 1/sqrt(2) per phase, so the amplitude by 2^(-H/2): 1/sqrt(2) for the
     * book's H = 1 (beta = 4). */
    const float phase_factor = (float)exp2_det(-0.25 * ((double)beta - 2.0));
    float amplitude = 1.0f;
    if (wrap) {
        float c = uniform_signed(draw(key, 0));
        h[0] = h[m] = h[(size_t)m * n] = h[(size_t)m * n + m] = c;
    } else {
        h[0] = uniform_signed(draw(key, 0));
        h[m] = uniform_signed(draw(key, m));
        h[(size_t)m * n] = uniform_signed(draw(key, (uint64_t)m * n));
        h[(size_t)m * n + m] = uniform_signed(draw(key, (uint64_t)m * n + m));
    }
    /* One thread needs no pool (and the public entry point stays free of
     * allocations); the pieces cannot fail, so the runs return GEO_OK. */
    geo_thread_pool *pool = NULL;
    if (geo_thread_count(threads) > 1 && (s = geo_thread_pool_create(threads, f->allocator, &pool)) != GEO_OK)
        return s;
    for (uint32_t step = m; step > 1; step /= 2) {
        const uint32_t half = step / 2;
        const float level_scale = step == 2 ? cal.last : step == 4 ? cal.second : 1.0f;
        ds_job j = {h, n, m, step, half, wrap, false, 0.0f, key};
        /* Diamond phase: the centre of every square, from its four corners. */
        amplitude *= phase_factor;
        j.amplitude = amplitude * level_scale;
        (void)geo_thread_pool_run(pool, (ds_phase_rows(&j) + DS_BAND - 1) / DS_BAND, ds_band, &j);
        /* Square phase: the centre of every diamond, from its four tips
         * (three at the border unless wrapping). */
        amplitude *= phase_factor;
        j.amplitude = amplitude * level_scale;
        j.square = true;
        (void)geo_thread_pool_run(pool, (ds_phase_rows(&j) + DS_BAND - 1) / DS_BAND, ds_band, &j);
        if (wrap)
            memcpy(h + (size_t)m * n, h, (size_t)n * sizeof(float));
    }
    geo_thread_pool_destroy(pool);
    return GEO_OK;
}

geo_status geo_terrain_diamond_square(geo_heightfield *f, float beta, bool wrap, uint32_t seed)
{
    return diamond_square(f, beta, wrap, seed, 1);
}

/* ---- square-square ------------------------------------------------------ */

typedef struct ss_plan {
    uint32_t levels; /* refinements: the finest level is 2^levels wide */
    uint64_t key;
    float factor;    /* amplitude ratio per level, 2^-H */
    level_calibration cal;
} ss_plan;

static geo_status ss_plan_init(ss_plan *p, uint32_t n, float beta, uint32_t seed)
{
    if (!is_pow2(n) || n < 2)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "square-square: size %u is not 2^n", n);
    geo_status s = resolve_fractal_beta(&beta, SS_BETA_MAX, "square-square");
    if (s)
        return s;
    p->levels = 0;
    while ((1u << p->levels) < n)
        p->levels++;
    p->key = stream_key(seed, 0x53515351u);
    p->factor = (float)exp2_det(-0.5 * ((double)beta - 2.0)); /* spacing halves per level */
    p->cal = calibration_at(ss_calibration, sizeof ss_calibration / sizeof *ss_calibration, beta);
    return GEO_OK;
}

/* Level k + 1 (2m x 2m) from level k (m x m, m = 2^k): every sample splits
 * into a 2 x 2 block with the (9, 3, 3, 1)/16 filter towards each child's
 * own side (a periodic biquadratic B-spline refinement), plus noise. */
static void ss_refine(const ss_plan *p, uint32_t k, float amplitude, const float *src, float *dst)
{
    const uint32_t m = 1u << k, m2 = 2 * m, mask = m - 1;
    if (k + 1 == p->levels)
        amplitude *= p->cal.last;
    else if (k + 2 == p->levels)
        amplitude *= p->cal.second;
    for (uint32_t y = 0; y < m2; y++) {
        const uint32_t py = y >> 1, qy = (y & 1) ? ((py + 1) & mask) : ((py + mask) & mask);
        const float *r0 = src + (size_t)py * m, *r1 = src + (size_t)qy * m;
        float *out = dst + (size_t)y * m2;
        const uint64_t base = ((uint64_t)k << 40) + (uint64_t)y * m2;
        for (uint32_t x = 0; x < m2; x++) {
            const uint32_t px = x >> 1, qx = (x & 1) ? ((px + 1) & mask) : ((px + mask) & mask);
            float v = (9.0f * r0[px] + 3.0f * r0[qx] + 3.0f * r1[px] + r1[qx]) * 0.0625f;
            out[x] = v + amplitude * uniform_signed(draw(p->key, base + x));
        }
    }
}

geo_status geo_terrain_square_square(geo_heightfield *f, float beta, uint32_t seed)
{
    if (f->width != f->height)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "square-square: size %ux%u is not (2^n)^2", f->width,
                        f->height);
    ss_plan p;
    geo_status s = ss_plan_init(&p, f->width, beta, seed);
    if (s)
        return s;
    const uint32_t n = f->width;
    float *tmp = geo_alloc(f->allocator, (size_t)n * n * sizeof(float));
    if (!tmp)
        return geo_fail_oom();
    /* Levels alternate between the two buffers so the last lands in f->data. */
    float *src = (p.levels & 1) ? tmp : f->data, *dst = (p.levels & 1) ? f->data : tmp;
    src[0] = 0.0f;
    float amplitude = 1.0f;
    for (uint32_t k = 0; k < p.levels; k++) {
        amplitude *= p.factor;
        ss_refine(&p, k, amplitude, src, dst);
        float *t = src;
        src = dst;
        dst = t;
    }
    geo_free(f->allocator, tmp, (size_t)n * n * sizeof(float));
    return GEO_OK;
}

geo_status geo_terrain_square_square_pyramid(const geo_allocator *allocator, uint32_t size, float beta, uint32_t seed,
                                             uint64_t memory_limit, geo_terrain_pyramid **out)
{
    *out = NULL;
    if (size > GEO_TERRAIN_MAX_SIZE)
        return geo_fail(GEO_ERR_LIMIT, "square-square: size %u exceeds %u", size, GEO_TERRAIN_MAX_SIZE);
    ss_plan p;
    geo_status s = ss_plan_init(&p, size, beta, seed);
    if (s)
        return s;
    /* Every level, checked before the first allocation: about 4/3 of the finest. */
    uint64_t bytes = sizeof(geo_terrain_pyramid) + (p.levels + 1) * (uint64_t)sizeof(geo_heightfield *);
    for (uint32_t k = 0; k <= p.levels; k++)
        bytes += field_floats(1u << k, 1u << k) * sizeof(float) + 64 + sizeof(geo_heightfield);
    char what[96];
    snprintf(what, sizeof what, "square-square: the pyramid of a %ux%u field", size, size);
    s = check_bytes(bytes, memory_limit, what);
    if (s)
        return s;
    geo_terrain_pyramid *py = geo_alloc(allocator, sizeof *py);
    if (!py)
        return geo_fail_oom();
    memset(py, 0, sizeof *py);
    py->allocator = allocator;
    py->capacity = p.levels + 1;
    py->level = geo_alloc(allocator, py->capacity * sizeof *py->level);
    if (!py->level) {
        geo_free(allocator, py, sizeof *py);
        return geo_fail_oom();
    }
    float amplitude = 1.0f;
    for (uint32_t k = 0; k <= p.levels; k++) {
        s = geo_heightfield_create(allocator, 1u << k, 1u << k, memory_limit, &py->level[k]);
        if (s) {
            geo_terrain_pyramid_destroy(py);
            return s;
        }
        py->levels = k + 1;
        if (k == 0) {
            py->level[0]->data[0] = 0.0f;
            continue;
        }
        amplitude *= p.factor;
        ss_refine(&p, k - 1, amplitude, py->level[k - 1]->data, py->level[k]->data);
    }
    *out = py;
    return GEO_OK;
}

void geo_terrain_pyramid_destroy(geo_terrain_pyramid *py)
{
    if (!py)
        return;
    for (uint32_t k = 0; k < py->levels; k++)
        geo_heightfield_destroy(py->level[k]);
    geo_free(py->allocator, py->level, py->capacity * sizeof *py->level);
    geo_free(py->allocator, py, sizeof *py);
}

/* ---- FFT spectral synthesis --------------------------------------------- */

#if defined(GEO_HAVE_FFTW)
/* FFTW's planner is not reentrant; making it thread-safe installs a lock
 * inside FFTW once per process, hence the one static here. */
static pthread_once_t fftw_once = PTHREAD_ONCE_INIT;
static void fftw_make_safe(void)
{
    fftwf_make_planner_thread_safe();
}
#endif

/* Two approximately Gaussian values of unit variance (Irwin-Hall, two
 * 16-bit uniforms each): the field is a sum over millions of them, so its
 * distribution is Gaussian regardless; this is 10x cheaper than Box-Muller. */
static inline void gaussian_pair(uint64_t h, float *a, float *b)
{
    const float scale = 2.4494897f / 65536.0f; /* sqrt(6) / 2^16 */
    int32_t s0 = (int32_t)(h & 0xFFFF) + (int32_t)((h >> 16) & 0xFFFF) - 65535;
    int32_t s1 = (int32_t)((h >> 32) & 0xFFFF) + (int32_t)(h >> 48) - 65535;
    *a = (float)s0 * scale;
    *b = (float)s1 * scale;
}

geo_status geo_terrain_fft(geo_heightfield *f, float beta, uint32_t seed)
{
#if !defined(GEO_HAVE_FFTW)
    (void)f; (void)beta; (void)seed;
    return geo_fail(GEO_ERR_UNSUPPORTED, "fft terrain: this build has no FFTW");
#else
    if (f->width != f->height || f->width < 2 || (f->width & 1))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "fft: size %ux%u is not square and even", f->width, f->height);
    if (beta == 0.0f)
        beta = 2.0f;
    if (!(beta > 0.0f && beta <= 8.0f))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "fft: beta %g outside (0, 8]", (double)beta);
    const uint32_t n = f->width, hc = n / 2 + 1; /* complex columns of the half spectrum */
    /* In place: the spectrum's rows of hc complex values occupy n + 2 floats. */
    fftwf_complex *spec = (fftwf_complex *)(void *)f->data;
    pthread_once(&fftw_once, fftw_make_safe);
    fftwf_plan plan = fftwf_plan_dft_c2r_2d((int)n, (int)n, spec, f->data, FFTW_ESTIMATE);
    if (!plan)
        return geo_fail(GEO_ERR_UNSUPPORTED, "fft: FFTW could not plan a %ux%u transform", n, n);
    const uint64_t key = stream_key(seed, 0x46465431u);
    /* amplitude = r^-(beta/2) = (r^2)^-(beta/4); the common betas need only sqrt. */
    const int exact = beta == 1.0f ? 1 : beta == 2.0f ? 2 : beta == 3.0f ? 3 : beta == 4.0f ? 4 : 0;
    const double quarter = -0.25 * (double)beta;
    for (uint32_t ky = 0; ky < n; ky++) {
        int64_t fy = ky <= n / 2 ? (int64_t)ky : (int64_t)ky - n;
        fftwf_complex *row = spec + (size_t)ky * hc;
        const uint64_t base = (uint64_t)ky * hc;
        for (uint32_t kx = 0; kx < hc; kx++) {
            float r2 = (float)(fy * fy + (int64_t)kx * kx);
            float amp;
            switch (exact) {
            case 1: amp = 1.0f / sqrtf(sqrtf(r2)); break;
            case 2: amp = 1.0f / sqrtf(r2); break;
            case 3: amp = 1.0f / (sqrtf(r2) * sqrtf(sqrtf(r2))); break;
            case 4: amp = 1.0f / r2; break;
            default: amp = (float)pow_det((double)r2, quarter); break;
            }
            float a, b;
            gaussian_pair(draw(key, base + kx), &a, &b);
            row[kx][0] = amp * a;
            row[kx][1] = amp * b;
        }
    }
    /* The columns kx = 0 and kx = n/2 are their own mirror images: make them
     * Hermitian, or the inverse transform keeps only their symmetric part
     * and halves the power of the lowest frequencies. */
    for (uint32_t kx = 0; kx < hc; kx += n / 2) {
        for (uint32_t ky = 1; ky < n / 2; ky++) {
            spec[(size_t)(n - ky) * hc + kx][0] = spec[(size_t)ky * hc + kx][0];
            spec[(size_t)(n - ky) * hc + kx][1] = -spec[(size_t)ky * hc + kx][1];
        }
        spec[kx][1] = 0.0f;
        spec[(size_t)(n / 2) * hc + kx][1] = 0.0f;
    }
    spec[0][0] = spec[0][1] = 0.0f; /* zero mean */
    fftwf_execute(plan);
    fftwf_destroy_plan(plan);
    /* Close the padding: row y moves from y * (n + 2) to y * n. */
    for (uint32_t y = 1; y < n; y++)
        memmove(f->data + (size_t)y * n, f->data + (size_t)y * (n + 2), (size_t)n * sizeof(float));
    return GEO_OK;
#endif
}

geo_status geo_heightfield_spectral_slope(const geo_heightfield *f, uint32_t n, bool window, double *beta)
{
    return geo_heightfield_spectral_slope_range(f, n, window, 1.0, n / 4.0, beta);
}

geo_status geo_heightfield_spectral_slope_range(const geo_heightfield *f, uint32_t n, bool window, double f_lo,
                                                double f_hi, double *beta)
{
#if !defined(GEO_HAVE_FFTW)
    (void)f; (void)n; (void)window; (void)f_lo; (void)f_hi; (void)beta;
    return geo_fail(GEO_ERR_UNSUPPORTED, "spectral slope: this build has no FFTW");
#else
    if (n < 16 || n > f->width || n > f->height)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "spectral slope: block %u outside 16..min(%u, %u)", n,
                        f->width, f->height);
    if (!(f_lo >= 1.0 && f_hi > f_lo && f_hi <= n / 2.0))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "spectral slope: range [%g, %g) outside [1, %u]", f_lo, f_hi, n / 2);
    const uint32_t hc = n / 2 + 1;
    float *in = fftwf_malloc(sizeof(float) * (size_t)n * n);
    fftwf_complex *out = fftwf_malloc(sizeof(fftwf_complex) * (size_t)n * hc);
    if (!in || !out) {
        fftwf_free(in);
        fftwf_free(out);
        return geo_fail_oom();
    }
    pthread_once(&fftw_once, fftw_make_safe);
    fftwf_plan plan = fftwf_plan_dft_r2c_2d((int)n, (int)n, in, out, FFTW_ESTIMATE);
    double mean = 0.0;
    for (uint32_t y = 0; y < n; y++)
        for (uint32_t x = 0; x < n; x++)
            mean += f->data[(size_t)y * f->width + x];
    mean /= (double)n * n;
    for (uint32_t y = 0; y < n; y++) {
        double wy = window ? 0.5 - 0.5 * cos(6.283185307179586 * (y + 0.5) / n) : 1.0;
        for (uint32_t x = 0; x < n; x++) {
            double wx = window ? 0.5 - 0.5 * cos(6.283185307179586 * (x + 0.5) / n) : 1.0;
            in[(size_t)y * n + x] = (float)((f->data[(size_t)y * f->width + x] - mean) * wx * wy);
        }
    }
    fftwf_execute(plan);
    fftwf_destroy_plan(plan);
    /* Log-spaced bins, 4 per octave, over 1 <= |f| < n/4. */
    enum { PER_OCTAVE = 4, MAX_BINS = 4 * 32 };
    double power[MAX_BINS] = {0}, logr[MAX_BINS] = {0};
    uint64_t count[MAX_BINS] = {0};
    const double rmax = f_hi;
    for (uint32_t ky = 0; ky < n; ky++) {
        double fy = ky <= n / 2 ? (double)ky : (double)ky - n;
        for (uint32_t kx = 0; kx < hc; kx++) {
            double r = sqrt(fy * fy + (double)kx * kx);
            if (r < f_lo || r >= rmax)
                continue;
            int bin = (int)floor(PER_OCTAVE * log2(r));
            if (bin < 0 || bin >= MAX_BINS)
                continue;
            const float *c = out[(size_t)ky * hc + kx];
            double p = (double)c[0] * c[0] + (double)c[1] * c[1];
            if (!(p > 0.0))
                continue;
            power[bin] += log(p); /* summed logs: see the fit below */
            logr[bin] += log(r);
            count[bin]++;
        }
    }
    fftwf_free(in);
    fftwf_free(out);
    /* Each bin contributes (mean log |f|, mean log power), weighted by its
     * sample count (the inverse variance of a mean of logs). Averaging logs
     * keeps log P = c - beta log |f| exact within a bin however its
     * frequencies are spread, and the log of an exponential periodogram
     * value is biased by the same constant (-Euler's gamma) in every bin, so
     * the slope is unbiased; the weights keep the sparse low bins (2 or 3
     * samples, log-power deviation 1.28 each) from dominating it. */
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    int bins = 0;
    for (int b = 0; b < MAX_BINS; b++) {
        if (!count[b])
            continue;
        double w = (double)count[b], x = logr[b] / w, y = power[b] / w;
        sw += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
        bins++;
    }
    double den = sw * sxx - sx * sx;
    if (bins < 3 || !(den > 0.0))
        return geo_fail(GEO_ERR_INVALID_DATA, "spectral slope: a constant field has no spectrum");
    *beta = -(sw * sxy - sx * sy) / den;
    return GEO_OK;
#endif
}

/* ---- noise terrain ------------------------------------------------------ */

/* threads: as geo_terrain_options.threads; the rows are spread over the
 * pool in bands fixed by the size (internal/noise_grid.h). */
static geo_status terrain_noise(geo_heightfield *f, const geo_fbm_options *options, float frequency, bool tile,
                                uint32_t seed, uint32_t threads)
{
    geo_fbm_options o;
    geo_status s = geo_fbm_options_resolve(options, &o);
    if (s)
        return s;
    if (frequency == 0.0f)
        frequency = 8.0f;
    if (!(frequency > 0.0f && frequency <= 65536.0f))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "noise terrain: frequency %g outside (0, 65536]",
                        (double)frequency);
    if (tile) {
        if (frequency != floorf(frequency))
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "noise terrain: tiling needs an integer frequency, got %g",
                            (double)frequency);
        o.period = (uint32_t)frequency;
        s = geo_fbm_options_resolve(&o, &o);
        if (s)
            return s;
    }
    const float dx = frequency / (float)f->width;
    return geo_fbm2_grid_threads(f->allocator, 0.0f, dx, 0.0f, dx, f->width, f->height, &o, seed, f->data,
                                 f->width, threads);
}

geo_status geo_terrain_noise(geo_heightfield *f, const geo_fbm_options *options, float frequency, bool tile,
                             uint32_t seed)
{
    return terrain_noise(f, options, frequency, tile, seed, 1);
}

/* ---- erosion ------------------------------------------------------------ */

geo_status geo_terrain_erode_thermal(geo_heightfield *f, const geo_thermal_options *options)
{
    geo_thermal_options o = options ? *options : (geo_thermal_options){0, 0, 0};
    if (o.iterations == 0)
        o.iterations = 50;
    if (o.talus == 0.0f)
        o.talus = 4.0f / (float)f->width;
    if (o.rate == 0.0f)
        o.rate = 0.5f;
    if (!(o.talus >= 0.0f) || !(o.rate > 0.0f && o.rate <= 1.0f) || o.iterations > 100000)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "thermal erosion: talus >= 0, rate in (0, 1], iterations <= 100000");
    const uint32_t w = f->width, h = f->height;
    float *delta = geo_alloc(f->allocator, (size_t)w * h * sizeof(float));
    if (!delta)
        return geo_fail_oom();
    float *d = f->data;
    static const int ox[4] = {1, -1, 0, 0}, oy[4] = {0, 0, 1, -1};
    for (uint32_t it = 0; it < o.iterations; it++) {
        memset(delta, 0, (size_t)w * h * sizeof(float));
        for (uint32_t y = 0; y < h; y++)
            for (uint32_t x = 0; x < w; x++) {
                const size_t i = (size_t)y * w + x;
                float excess[4], total = 0.0f, largest = 0.0f;
                for (int k = 0; k < 4; k++) {
                    int64_t nx = (int64_t)x + ox[k], ny = (int64_t)y + oy[k];
                    excess[k] = 0.0f;
                    if (nx < 0 || ny < 0 || nx >= w || ny >= h)
                        continue;
                    float e = d[i] - d[(size_t)ny * w + (size_t)nx] - o.talus;
                    if (e > 0.0f) {
                        excess[k] = e;
                        total += e;
                        largest = e > largest ? e : largest;
                    }
                }
                if (total <= 0.0f)
                    continue;
                /* Move half the largest excess (times rate), shared by excess. */
                float moved = 0.5f * o.rate * largest, given = 0.0f;
                for (int k = 0; k < 4; k++)
                    if (excess[k] > 0.0f) {
                        float part = moved * (excess[k] / total);
                        delta[(size_t)((int64_t)y + oy[k]) * w + (size_t)((int64_t)x + ox[k])] += part;
                        given += part;
                    }
                delta[i] -= given;
            }
        for (size_t i = 0; i < (size_t)w * h; i++)
            d[i] += delta[i];
    }
    geo_free(f->allocator, delta, (size_t)w * h * sizeof(float));
    return GEO_OK;
}

static inline float bilinear(const float *d, uint32_t w, uint32_t x, uint32_t y, float u, float v)
{
    const float *p = d + (size_t)y * w + x;
    return (p[0] * (1.0f - u) + p[1] * u) * (1.0f - v) + (p[w] * (1.0f - u) + p[w + 1] * u) * v;
}

geo_status geo_terrain_erode_hydraulic(geo_heightfield *f, const geo_hydraulic_options *options)
{
    geo_hydraulic_options o;
    if (options)
        o = *options;
    else
        memset(&o, 0, sizeof o);
    const uint32_t w = f->width, h = f->height;
    if (w < 3 || h < 3)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "hydraulic erosion: field %ux%u too small", w, h);
    if (o.droplets == 0)
        o.droplets = (uint32_t)(((uint64_t)w * h / 4) > UINT32_MAX ? UINT32_MAX : (uint64_t)w * h / 4);
    if (o.max_steps == 0) o.max_steps = 64;
    if (o.inertia == 0.0f) o.inertia = 0.05f;
    if (o.capacity == 0.0f) o.capacity = 4.0f;
    if (o.erosion == 0.0f) o.erosion = 0.3f;
    if (o.deposition == 0.0f) o.deposition = 0.3f;
    if (o.evaporation == 0.0f) o.evaporation = 0.01f;
    if (o.min_slope == 0.0f) o.min_slope = 0.01f;
    if (!(o.inertia >= 0.0f && o.inertia < 1.0f) || !(o.erosion > 0.0f && o.erosion <= 1.0f) ||
        !(o.deposition > 0.0f && o.deposition <= 1.0f) || !(o.evaporation > 0.0f && o.evaporation < 1.0f) ||
        !(o.capacity > 0.0f) || o.max_steps > 100000)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "hydraulic erosion: parameter out of range");
    float *d = f->data;
    const uint64_t key = stream_key(o.seed, 0x48594452u);
    for (uint32_t drop = 0; drop < o.droplets; drop++) {
        uint64_t r = draw(key, drop);
        float px = (float)(r >> 40) * (1.0f / 16777216.0f) * (float)(w - 1);
        float py = (float)((r >> 8) & 0xFFFFFF) * (1.0f / 16777216.0f) * (float)(h - 1);
        float dx = 0.0f, dy = 0.0f, speed = 1.0f, water = 1.0f, sediment = 0.0f;
        for (uint32_t step = 0; step < o.max_steps; step++) {
            uint32_t ix = (uint32_t)px, iy = (uint32_t)py;
            if (ix >= w - 1 || iy >= h - 1)
                break;
            float u = px - (float)ix, v = py - (float)iy;
            const float *c = d + (size_t)iy * w + ix;
            float gx = (c[1] - c[0]) * (1.0f - v) + (c[w + 1] - c[w]) * v;
            float gy = (c[w] - c[0]) * (1.0f - u) + (c[w + 1] - c[1]) * u;
            float height = bilinear(d, w, ix, iy, u, v);
            dx = dx * o.inertia - gx * (1.0f - o.inertia);
            dy = dy * o.inertia - gy * (1.0f - o.inertia);
            float len = sqrtf(dx * dx + dy * dy);
            if (!(len > 1e-12f))
                break;
            dx /= len;
            dy /= len;
            float nx = px + dx, ny = py + dy;
            if (!(nx >= 0.0f && ny >= 0.0f && nx < (float)(w - 1) && ny < (float)(h - 1)))
                break;
            uint32_t jx = (uint32_t)nx, jy = (uint32_t)ny;
            float dh = bilinear(d, w, jx, jy, nx - (float)jx, ny - (float)jy) - height;
            float slope = -dh > o.min_slope ? -dh : o.min_slope;
            float cap = slope * speed * water * o.capacity;
            float w00 = (1.0f - u) * (1.0f - v), w10 = u * (1.0f - v), w01 = (1.0f - u) * v, w11 = u * v;
            float *cm = d + (size_t)iy * w + ix;
            if (sediment > cap || dh > 0.0f) {
                float amount = dh > 0.0f ? (dh < sediment ? dh : sediment) : (sediment - cap) * o.deposition;
                sediment -= amount;
                cm[0] += amount * w00;
                cm[1] += amount * w10;
                cm[w] += amount * w01;
                cm[w + 1] += amount * w11;
            } else {
                float amount = (cap - sediment) * o.erosion;
                if (amount > -dh)
                    amount = -dh;
                cm[0] -= amount * w00;
                cm[1] -= amount * w10;
                cm[w] -= amount * w01;
                cm[w + 1] -= amount * w11;
                sediment += amount;
            }
            float s2 = speed * speed - dh * 4.0f;
            speed = s2 > 0.0f ? sqrtf(s2) : 0.0f;
            water *= 1.0f - o.evaporation;
            px = nx;
            py = ny;
        }
    }
    return GEO_OK;
}

/* ---- all-in-one ----------------------------------------------------------- */

static const char *const method_names[] = {"fft", "diamond-square", "square-square", "midpoint", "perlin",
                                           "simplex", "fbm", "ridged", "turbulence"};

geo_status geo_terrain_method_from_name(const char *name, geo_terrain_method *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(method_names, GEO_COUNT_OF(method_names), "method", name, &value);
    if (!s)
        *out = (geo_terrain_method)value;
    return s;
}

const char *geo_terrain_method_name(geo_terrain_method m)
{
    return (unsigned)m < sizeof method_names / sizeof *method_names ? method_names[m] : "unknown";
}

geo_terrain_options geo_terrain_options_default(void)
{
    geo_terrain_options o;
    memset(&o, 0, sizeof o);
    return o;
}

uint32_t geo_terrain_valid_size(geo_terrain_method m, uint32_t size)
{
    uint64_t p = 1;
    switch (m) {
    case GEO_TERRAIN_DIAMOND_SQUARE:
    case GEO_TERRAIN_MIDPOINT:
        while (p + 1 < size)
            p *= 2;
        return p + 1 > UINT32_MAX ? UINT32_MAX : (uint32_t)(p + 1 < 3 ? 3 : p + 1);
    case GEO_TERRAIN_SQUARE_SQUARE:
        while (p < size)
            p *= 2;
        return p > UINT32_MAX ? UINT32_MAX : (uint32_t)(p < 2 ? 2 : p);
    case GEO_TERRAIN_FFT:
        return size < 2 ? 2 : size + (size & 1);
    default:
        return size < 2 ? 2 : size;
    }
}

geo_status geo_terrain_generate(const geo_terrain_options *options, geo_heightfield **out,
                                geo_terrain_stats *stats)
{
    *out = NULL;
    geo_terrain_options o = options ? *options : geo_terrain_options_default();
    geo_terrain_stats st;
    memset(&st, 0, sizeof st);
    if ((unsigned)o.method > GEO_TERRAIN_TURBULENCE)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "terrain: unknown method %d", (int)o.method);
    if (o.size == 0)
        o.size = (o.method == GEO_TERRAIN_DIAMOND_SQUARE || o.method == GEO_TERRAIN_MIDPOINT) ? 257 : 256;
    if (o.size > GEO_TERRAIN_MAX_SIZE)
        return geo_fail(GEO_ERR_LIMIT, "terrain: size %u exceeds %u", o.size, GEO_TERRAIN_MAX_SIZE);
    const char *name = geo_terrain_method_name(o.method);
    uint32_t size = geo_terrain_valid_size(o.method, o.size);
    st.requested_size = o.size;
    if (size != o.size) {
        const char *need = o.method == GEO_TERRAIN_SQUARE_SQUARE ? "a size of 2^n"
                           : o.method == GEO_TERRAIN_FFT         ? "an even size"
                           : o.method == GEO_TERRAIN_DIAMOND_SQUARE || o.method == GEO_TERRAIN_MIDPOINT
                               ? "a size of 2^n + 1"
                               : "a size of at least 2";
        if (o.reject_bad_size)
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "terrain %s: size %u rejected, the method needs %s", name,
                            o.size, need);
        st.size_rounded = true;
        snprintf(st.warning, sizeof st.warning, "%s needs %s: %u rounded up to %u", name, need, o.size,
                 size);
    }
    if (size > GEO_TERRAIN_MAX_SIZE)
        return geo_fail(GEO_ERR_LIMIT, "terrain: size %u exceeds %u", size, GEO_TERRAIN_MAX_SIZE);
    uint32_t height = o.method == GEO_TERRAIN_MIDPOINT ? 1 : size;
    /* Everything the method will allocate, checked before the first allocation. */
    uint64_t bytes = field_floats(size, height) * sizeof(float) + 64;
    if (o.method == GEO_TERRAIN_SQUARE_SQUARE)
        bytes += (uint64_t)size * size * sizeof(float);
    st.bytes = bytes;
    char what[96];
    snprintf(what, sizeof what, "terrain %s: a %ux%u field", name, size, height);
    geo_status s = check_bytes(bytes, o.memory_limit, what);
    if (s)
        return s;
    geo_heightfield *f;
    s = geo_heightfield_create(o.allocator, size, height, o.memory_limit, &f);
    if (s)
        return s;
    geo_fbm_options fbm = o.fbm;
    /* Diamond-square and square-square take beta; a roughness H means 2H + 2. */
    const float fractal_beta = o.beta != 0.0f ? o.beta : o.roughness != 0.0f ? 2.0f * o.roughness + 2.0f : 0.0f;
    switch (o.method) {
    case GEO_TERRAIN_FFT: s = geo_terrain_fft(f, o.beta, o.seed); break;
    case GEO_TERRAIN_DIAMOND_SQUARE: s = diamond_square(f, fractal_beta, o.tile, o.seed, o.threads); break;
    case GEO_TERRAIN_SQUARE_SQUARE: s = geo_terrain_square_square(f, fractal_beta, o.seed); break;
    case GEO_TERRAIN_MIDPOINT: s = geo_terrain_midpoint_1d(f->data, size, o.roughness, o.seed); break;
    case GEO_TERRAIN_PERLIN:
    case GEO_TERRAIN_SIMPLEX:
        fbm.octaves = 1;
        fbm.kind = GEO_FBM_SUM;
        fbm.basis = o.method == GEO_TERRAIN_SIMPLEX ? GEO_NOISE_SIMPLEX : GEO_NOISE_PERLIN;
        s = terrain_noise(f, &fbm, o.frequency, o.tile, o.seed, o.threads);
        break;
    default:
        fbm.kind = o.method == GEO_TERRAIN_RIDGED ? GEO_FBM_RIDGED
                   : o.method == GEO_TERRAIN_TURBULENCE ? GEO_FBM_TURBULENCE
                                                        : GEO_FBM_SUM;
        s = terrain_noise(f, &fbm, o.frequency, o.tile, o.seed, o.threads);
        break;
    }
    if (s) {
        geo_heightfield_destroy(f);
        return s;
    }
    st.width = f->width;
    st.height = f->height;
    if (stats)
        *stats = st;
    *out = f;
    return GEO_OK;
}

/* ---- heightfield -> mesh ------------------------------------------------ */

static void mesh_defaults(const geo_terrain_mesh_options *in, float *cell, float *scale)
{
    *cell = in && in->cell_size > 0.0f ? in->cell_size : 1.0f;
    *scale = in && in->height_scale != 0.0f ? in->height_scale : 1.0f;
}

static void grid_normal(const geo_heightfield *f, uint32_t x, uint32_t y, float cell, float scale, float *n)
{
    const uint32_t w = f->width, h = f->height;
    uint32_t x0 = x ? x - 1 : x, x1 = x + 1 < w ? x + 1 : x;
    uint32_t y0 = y ? y - 1 : y, y1 = y + 1 < h ? y + 1 : y;
    float dhdx = (f->data[(size_t)y * w + x1] - f->data[(size_t)y * w + x0]) * scale / ((float)(x1 - x0) * cell);
    float dhdz = (f->data[(size_t)y1 * w + x] - f->data[(size_t)y0 * w + x]) * scale / ((float)(y1 - y0) * cell);
    if (x1 == x0)
        dhdx = 0.0f;
    if (y1 == y0)
        dhdz = 0.0f;
    float len = sqrtf(dhdx * dhdx + 1.0f + dhdz * dhdz);
    n[0] = -dhdx / len;
    n[1] = 1.0f / len;
    n[2] = -dhdz / len;
}

static void set_grid_vertex(geo_mesh *m, uint32_t v, const geo_heightfield *f, uint32_t x, uint32_t y, float cell,
                            float scale)
{
    m->positions[(size_t)v * 3 + 0] = (float)x * cell;
    m->positions[(size_t)v * 3 + 1] = f->data[(size_t)y * f->width + x] * scale;
    m->positions[(size_t)v * 3 + 2] = (float)y * cell;
    grid_normal(f, x, y, cell, scale, m->normals + (size_t)v * 3);
    m->uvs[(size_t)v * 2 + 0] = f->width > 1 ? (float)x / (float)(f->width - 1) : 0.0f;
    m->uvs[(size_t)v * 2 + 1] = f->height > 1 ? (float)y / (float)(f->height - 1) : 0.0f;
}

uint64_t geo_terrain_mesh_bytes(uint32_t width, uint32_t height)
{
    /* positions, normals, uvs per vertex; 3 indices and an offset per triangle; one row of faces */
    uint64_t verts = (uint64_t)width * height, tris = 2ull * (width ? width - 1 : 0) * (height ? height - 1 : 0);
    return verts * 32 + tris * 16 + (uint64_t)width * 24;
}

geo_status geo_heightfield_to_mesh(const geo_heightfield *f, const geo_terrain_mesh_options *options,
                                   geo_mesh **out)
{
    *out = NULL;
    const uint32_t w = f->width, h = f->height;
    if (w < 2 || h < 2)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "terrain mesh: field %ux%u has no cells", w, h);
    uint64_t verts = (uint64_t)w * h, tris = 2ull * (w - 1) * (h - 1);
    if (verts >= UINT32_MAX || tris * 3 >= UINT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "terrain mesh: %ux%u exceeds 32-bit indices", w, h);
    geo_status s = geo_check_memory(geo_terrain_mesh_bytes(w, h), options ? options->memory_limit : 0,
                                    "terrain mesh: a %ux%u grid makes %llu vertices and %llu triangles", w, h,
                                    (unsigned long long)verts, (unsigned long long)tris);
    if (s)
        return s;
    float cell, scale;
    mesh_defaults(options, &cell, &scale);
    geo_mesh *m;
    if ((s = geo_mesh_create(f->allocator, &m)))
        return s;
    s = geo_mesh_reserve(m, (uint32_t)verts, (uint32_t)tris, (uint32_t)(tris * 3));
    uint32_t first = 0;
    if (!s)
        s = geo_mesh_enable_attributes(m, GEO_ATTR_NORMAL | GEO_ATTR_UV);
    if (!s)
        s = geo_mesh_add_vertices(m, (uint32_t)verts, &first);
    uint32_t *row = NULL;
    const size_t row_bytes = (size_t)(w - 1) * 6 * sizeof(uint32_t);
    if (!s && !(row = geo_alloc(f->allocator, row_bytes)))
        s = geo_fail_oom();
    for (uint32_t y = 0; y < h && !s; y++)
        for (uint32_t x = 0; x < w; x++)
            set_grid_vertex(m, y * w + x, f, x, y, cell, scale);
    for (uint32_t y = 0; y + 1 < h && !s; y++) {
        for (uint32_t x = 0; x + 1 < w; x++) {
            uint32_t v00 = y * w + x, v10 = v00 + 1, v01 = v00 + w, v11 = v01 + 1;
            uint32_t *t = row + (size_t)x * 6;
            t[0] = v00; t[1] = v01; t[2] = v10;
            t[3] = v10; t[4] = v01; t[5] = v11;
        }
        s = geo_mesh_add_faces(m, row, 2 * (w - 1), 3);
    }
    geo_free(f->allocator, row, row_bytes);
    if (s) {
        geo_mesh_destroy(m);
        return s;
    }
    *out = m;
    return GEO_OK;
}

/* ---- geomipmapping --------------------------------------------------------- */

float geo_terrain_lod_allowed_error(const geo_terrain_lod_options *o, float distance)
{
    float pixels = o->pixel_error > 0.0f ? o->pixel_error : 1.0f;
    float viewport = o->viewport_height > 0.0f ? o->viewport_height : 1080.0f;
    float fov = o->fov_y_degrees > 0.0f ? o->fov_y_degrees : 60.0f;
    /* tan(fov / 2) by its own series: the library avoids libm's last-bit variation. */
    double half = (double)fov * 3.14159265358979323846 / 360.0;
    double sn = 0.0, cs = 0.0, term = 1.0;
    for (int k = 0; k < 20; k++) {
        if (k % 2 == 0)
            cs += (k % 4 == 0 ? 1.0 : -1.0) * term;
        else
            sn += (k % 4 == 1 ? 1.0 : -1.0) * term;
        term *= half / (double)(k + 1);
    }
    float allowed = (float)((double)pixels * (double)distance * 2.0 * (sn / cs) / (double)viewport);
    if (o->max_error > 0.0f && allowed > o->max_error)
        allowed = o->max_error;
    return allowed;
}

/* Largest |h - interpolated| over the grid samples inside triangle (a, b, c)
 * (grid coordinates), in field units. */
static float triangle_error(const geo_heightfield *f, const int32_t a[2], const int32_t b[2], const int32_t c[2])
{
    const uint32_t w = f->width;
    int64_t d = (int64_t)(b[0] - a[0]) * (c[1] - a[1]) - (int64_t)(b[1] - a[1]) * (c[0] - a[0]);
    if (d == 0)
        return 0.0f;
    int32_t x0 = a[0] < b[0] ? a[0] : b[0], x1 = a[0] > b[0] ? a[0] : b[0];
    int32_t y0 = a[1] < b[1] ? a[1] : b[1], y1 = a[1] > b[1] ? a[1] : b[1];
    x0 = c[0] < x0 ? c[0] : x0;
    x1 = c[0] > x1 ? c[0] : x1;
    y0 = c[1] < y0 ? c[1] : y0;
    y1 = c[1] > y1 ? c[1] : y1;
    double ha = f->data[(size_t)a[1] * w + a[0]], hb = f->data[(size_t)b[1] * w + b[0]],
           hc = f->data[(size_t)c[1] * w + c[0]];
    double worst = 0.0;
    for (int32_t y = y0; y <= y1; y++)
        for (int32_t x = x0; x <= x1; x++) {
            int64_t lb = (int64_t)(x - a[0]) * (c[1] - a[1]) - (int64_t)(y - a[1]) * (c[0] - a[0]);
            int64_t lc = (int64_t)(b[0] - a[0]) * (y - a[1]) - (int64_t)(b[1] - a[1]) * (x - a[0]);
            if (d < 0) {
                lb = -lb;
                lc = -lc;
            }
            int64_t ad = d < 0 ? -d : d;
            if (lb < 0 || lc < 0 || lb + lc > ad)
                continue;
            double interp = ha + (hb - ha) * ((double)lb / ad) + (hc - ha) * ((double)lc / ad);
            double e = fabs(f->data[(size_t)y * w + x] - interp);
            worst = e > worst ? e : worst;
        }
    return (float)worst;
}

/* The 8 rim points of a 3 x 3 block centred at (cx, cy) with half-size s,
 * counter-clockwise in grid coordinates from the (-s, -s) corner. Sides are
 * rim[0..2] (y = cy - s), rim[2..4] (x = cx + s), rim[4..6], rim[6..8 = 0]. */
static void block_rim(int32_t cx, int32_t cy, int32_t s, int32_t rim[9][2])
{
    static const int sx[9] = {-1, 0, 1, 1, 1, 0, -1, -1, -1}, sy[9] = {-1, -1, -1, 0, 1, 1, 1, 0, -1};
    for (int i = 0; i < 9; i++) {
        rim[i][0] = cx + sx[i] * s;
        rim[i][1] = cy + sy[i] * s;
    }
}

typedef struct lod_grid {
    uint32_t patch, levels, px, py; /* patch side - 1, levels, patches per axis */
} lod_grid;

/* Error of drawing patch (i, j) at `level`, covering both the plain and the
 * stitched form of every boundary side, so any neighbour configuration is bounded. */
static float patch_level_error(const geo_heightfield *f, const lod_grid *g, uint32_t i, uint32_t j, uint32_t level)
{
    const int32_t s = 1 << level, x0 = (int32_t)(i * g->patch), y0 = (int32_t)(j * g->patch);
    const int32_t blocks = (int32_t)g->patch / (2 * s);
    float worst = 0.0f;
    for (int32_t by = 0; by < blocks; by++)
        for (int32_t bx = 0; bx < blocks; bx++) {
            int32_t c[2] = {x0 + (2 * bx + 1) * s, y0 + (2 * by + 1) * s}, rim[9][2];
            block_rim(c[0], c[1], s, rim);
            for (int side = 0; side < 4; side++) {
                for (int k = 0; k < 2; k++) {
                    float e = triangle_error(f, c, rim[2 * side + k], rim[2 * side + k + 1]);
                    worst = e > worst ? e : worst;
                }
                bool on_boundary = (side == 0 && by == 0) || (side == 1 && bx == blocks - 1) ||
                                   (side == 2 && by == blocks - 1) || (side == 3 && bx == 0);
                if (on_boundary) {
                    float e = triangle_error(f, c, rim[2 * side], rim[2 * side + 2]);
                    worst = e > worst ? e : worst;
                }
            }
        }
    return worst;
}

static geo_status lod_vertex(geo_mesh *m, uint32_t *map, const geo_heightfield *f, int32_t x, int32_t y,
                             float cell, float scale, uint32_t *out)
{
    size_t key = (size_t)y * f->width + (size_t)x;
    if (map[key] == UINT32_MAX) {
        uint32_t v;
        geo_status s = geo_mesh_add_vertices(m, 1, &v);
        if (s)
            return s;
        set_grid_vertex(m, v, f, (uint32_t)x, (uint32_t)y, cell, scale);
        map[key] = v;
    }
    *out = map[key];
    return GEO_OK;
}

static geo_status lod_triangle(geo_mesh *m, uint32_t *map, const geo_heightfield *f, const int32_t *a,
                               const int32_t *b, const int32_t *c, float cell, float scale)
{
    uint32_t t[3];
    geo_status s = lod_vertex(m, map, f, a[0], a[1], cell, scale, &t[0]);
    if (!s)
        s = lod_vertex(m, map, f, b[0], b[1], cell, scale, &t[1]);
    if (!s)
        s = lod_vertex(m, map, f, c[0], c[1], cell, scale, &t[2]);
    if (s)
        return s;
    /* Up-facing (+y normal with grid y along +z) means clockwise in grid (x, y). */
    int64_t cross = (int64_t)(b[0] - a[0]) * (c[1] - a[1]) - (int64_t)(b[1] - a[1]) * (c[0] - a[0]);
    if (cross > 0) {
        uint32_t tmp = t[1];
        t[1] = t[2];
        t[2] = tmp;
    }
    return geo_mesh_add_face(m, t, 3);
}

geo_status geo_terrain_lod_mesh(const geo_heightfield *f, const geo_terrain_lod_options *options,
                                geo_mesh **out, geo_terrain_lod_stats *stats, uint8_t *patch_levels,
                                float *patch_allowed)
{
    *out = NULL;
    geo_terrain_lod_options o;
    if (options)
        o = *options;
    else
        memset(&o, 0, sizeof o);
    if (o.patch_size == 0)
        o.patch_size = 33;
    if (o.patch_size < 3 || !is_pow2(o.patch_size - 1) || o.patch_size > 4097)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "lod: patch size %u is not 2^p + 1 (3..4097)", o.patch_size);
    lod_grid g;
    g.patch = o.patch_size - 1;
    g.levels = 0;
    while ((1u << (g.levels + 1)) <= g.patch)
        g.levels++;
    if (f->width < o.patch_size || f->height < o.patch_size || (f->width - 1) % g.patch ||
        (f->height - 1) % g.patch)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT,
                        "lod: field %ux%u is not a whole number of %u-sample patches (use 2^n + 1)", f->width,
                        f->height, o.patch_size);
    for (int k = 0; k < 3; k++)
        if (!isfinite(o.eye[k]))
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "lod: eye position is not finite");
    g.px = (f->width - 1) / g.patch;
    g.py = (f->height - 1) / g.patch;
    const size_t patches = (size_t)g.px * g.py;
    uint64_t bytes = (uint64_t)f->width * f->height * 4 + patches * (g.levels * 4 + 8);
    char what[96];
    snprintf(what, sizeof what, "lod mesh: the patch errors and vertex map of a %ux%u field", f->width, f->height);
    geo_status s = check_bytes(bytes, o.mesh.memory_limit, what);
    if (s)
        return s;
    float cell, scale;
    mesh_defaults(&o.mesh, &cell, &scale);
    const geo_allocator *a = f->allocator;
    const size_t err_bytes = patches * g.levels * sizeof(float), map_bytes = (size_t)f->width * f->height * 4;
    float *err = geo_alloc(a, err_bytes);
    uint8_t *level = geo_alloc(a, patches);
    float *allowed = geo_alloc(a, patches * sizeof(float));
    uint32_t *map = geo_alloc(a, map_bytes);
    geo_mesh *m = NULL;
    if (!err || !level || !allowed || !map) {
        s = geo_fail_oom();
        goto done;
    }
    memset(map, 0xFF, (size_t)f->width * f->height * sizeof(uint32_t));
    /* Precompute each patch's error per level (monotone: a level never
     * counts as better than a finer one), then pick the coarsest allowed. */
    for (uint32_t j = 0; j < g.py; j++)
        for (uint32_t i = 0; i < g.px; i++) {
            size_t p = (size_t)j * g.px + i;
            float running = 0.0f, lo = INFINITY, hi = -INFINITY;
            for (uint32_t l = 0; l < g.levels; l++) {
                float e = patch_level_error(f, &g, i, j, l) * fabsf(scale);
                running = e > running ? e : running;
                err[p * g.levels + l] = running;
            }
            for (uint32_t y = j * g.patch; y <= (j + 1) * g.patch; y++)
                for (uint32_t x = i * g.patch; x <= (i + 1) * g.patch; x++) {
                    float v = f->data[(size_t)y * f->width + x] * scale;
                    lo = v < lo ? v : lo;
                    hi = v > hi ? v : hi;
                }
            /* Distance from the eye to the patch's bounding box. */
            float bmin[3] = {(float)(i * g.patch) * cell, lo, (float)(j * g.patch) * cell};
            float bmax[3] = {(float)((i + 1) * g.patch) * cell, hi, (float)((j + 1) * g.patch) * cell};
            double d2 = 0.0;
            for (int k = 0; k < 3; k++) {
                double e = o.eye[k] < bmin[k] ? bmin[k] - o.eye[k] : o.eye[k] > bmax[k] ? o.eye[k] - bmax[k] : 0.0;
                d2 += e * e;
            }
            allowed[p] = geo_terrain_lod_allowed_error(&o, (float)sqrt(d2));
            uint32_t best = 0;
            for (uint32_t l = 0; l < g.levels; l++)
                if (err[p * g.levels + l] <= allowed[p])
                    best = l;
            level[p] = (uint8_t)best;
        }
    /* Neighbours may differ by one level: refine the coarser side until they do. */
    for (bool changed = true; changed;) {
        changed = false;
        for (uint32_t j = 0; j < g.py; j++)
            for (uint32_t i = 0; i < g.px; i++) {
                size_t p = (size_t)j * g.px + i;
                const int64_t ii = i, jj = j, nb[4][2] = {{ii - 1, jj}, {ii + 1, jj}, {ii, jj - 1}, {ii, jj + 1}};
                for (int k = 0; k < 4; k++) {
                    if (nb[k][0] < 0 || nb[k][1] < 0 || nb[k][0] >= g.px || nb[k][1] >= g.py)
                        continue;
                    uint8_t ln = level[(size_t)nb[k][1] * g.px + (size_t)nb[k][0]];
                    if (level[p] > ln + 1) {
                        level[p] = (uint8_t)(ln + 1);
                        changed = true;
                    }
                }
            }
    }
    if ((s = geo_mesh_create(f->allocator, &m)))
        goto done;
    if ((s = geo_mesh_enable_attributes(m, GEO_ATTR_NORMAL | GEO_ATTR_UV)))
        goto done;
    geo_terrain_lod_stats st;
    memset(&st, 0, sizeof st);
    st.patches = (uint32_t)patches;
    st.levels = g.levels;
    st.full_triangles = 2u * (f->width - 1) * (f->height - 1);
    for (uint32_t j = 0; j < g.py && !s; j++)
        for (uint32_t i = 0; i < g.px && !s; i++) {
            size_t p = (size_t)j * g.px + i;
            const uint32_t l = level[p];
            const int32_t sz = 1 << l, blocks = (int32_t)g.patch / (2 * sz);
            const int32_t x0 = (int32_t)(i * g.patch), y0 = (int32_t)(j * g.patch);
            /* Coarser neighbour on side 0 (-y), 1 (+x), 2 (+y), 3 (-x)? */
            bool coarser[4] = {j > 0 && level[p - g.px] > l, i + 1 < g.px && level[p + 1] > l,
                               j + 1 < g.py && level[p + g.px] > l, i > 0 && level[p - 1] > l};
            st.level_histogram[l < 16 ? l : 15]++;
            float e = err[p * g.levels + l];
            st.max_error_bound = e > st.max_error_bound ? e : st.max_error_bound;
            for (int32_t by = 0; by < blocks && !s; by++)
                for (int32_t bx = 0; bx < blocks && !s; bx++) {
                    int32_t c[2] = {x0 + (2 * bx + 1) * sz, y0 + (2 * by + 1) * sz}, rim[9][2];
                    block_rim(c[0], c[1], sz, rim);
                    for (int side = 0; side < 4 && !s; side++) {
                        bool on_boundary = (side == 0 && by == 0) || (side == 1 && bx == blocks - 1) ||
                                           (side == 2 && by == blocks - 1) || (side == 3 && bx == 0);
                        if (on_boundary && coarser[side]) {
                            /* Figure 152: skip the middle vertex of this side. */
                            s = lod_triangle(m, map, f, c, rim[2 * side], rim[2 * side + 2], cell, scale);
                        } else {
                            s = lod_triangle(m, map, f, c, rim[2 * side], rim[2 * side + 1], cell, scale);
                            if (!s)
                                s = lod_triangle(m, map, f, c, rim[2 * side + 1], rim[2 * side + 2], cell, scale);
                        }
                    }
                }
        }
    if (s)
        goto done;
    st.vertices = m->vertex_count;
    st.triangles = m->face_count;
    if (stats)
        *stats = st;
    if (patch_levels)
        memcpy(patch_levels, level, patches);
    if (patch_allowed)
        memcpy(patch_allowed, allowed, patches * sizeof(float));
    *out = m;
    m = NULL;
done:
    geo_mesh_destroy(m);
    geo_free(a, err, err_bytes);
    geo_free(a, level, patches);
    geo_free(a, allowed, patches * sizeof(float));
    geo_free(a, map, map_bytes);
    return s;
}
