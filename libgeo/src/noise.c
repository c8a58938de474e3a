/* Gradient noise (book §9.6): improved Perlin noise, simplex noise, fractal sums.
 *
 * Determinism: only IEEE +, -, *, /, floor and comparisons, in a fixed order,
 * with FMA contraction off; the SSE2 row kernel performs exactly the scalar
 * operations lane by lane, so rows and points agree bit for bit.
 */
#include <math.h>
#include <string.h>

#include "geo/noise.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/noise_grid.h"
#include "internal/thread_pool.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

/* ---- lattice hashing ---------------------------------------------------- */

/* MurmurHash3's finaliser: a bijection on 32 bits with full avalanche. */
static inline uint32_t mix32(uint32_t h)
{
    h ^= h >> 16;
    h *= 0x85EBCA6Bu;
    h ^= h >> 13;
    h *= 0xC2B2AE35u;
    h ^= h >> 16;
    return h;
}

/* The hash of lattice row iy (per seed); combined with a column by hash_cell. */
static inline uint32_t hash_row(int32_t iy, uint32_t seed)
{
    return mix32((uint32_t)iy * 0x9E3779B1u ^ mix32(seed ^ 0x68E31DA4u));
}

static inline uint32_t hash_cell(int32_t ix, uint32_t row)
{
    return mix32((uint32_t)ix * 0x27D4EB2Fu + row);
}

/* Integer lattice coordinate of x; out-of-range values (|x| >= 2^31, NaN)
 * map to 0 so nothing overflows. */
static inline int32_t lattice_floor(float x, float *cell)
{
    float f = floorf(x);
    if (!(f > -2147483648.0f && f < 2147483648.0f))
        f = 0.0f;
    *cell = f;
    return (int32_t)f;
}

static inline int32_t wrap(int32_t i, uint32_t period)
{
    if (period == 0)
        return i;
    int64_t r = (int64_t)i % (int64_t)period;
    return (int32_t)(r < 0 ? r + period : r);
}

/* Perlin's quintic fade 6t^5 - 15t^4 + 10t^3 (C2 continuous, §9.6). */
static inline float fade(float t)
{
    return t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f);
}

static inline float clamp1(float v)
{
    return v < -1.0f ? -1.0f : v > 1.0f ? 1.0f : v;
}

/* ---- 2D Perlin: the row form ------------------------------------------
 *
 * With gradients g = (sx, sy), sx, sy in {-1, +1}, the four corner
 * contributions are affine in fx for a fixed row, so interpolating in y
 * first leaves n = A + u (B - A) with A = a0 + a1 fx and B = b0 + b1 fx.
 * This is Perlin's improved noise, evaluated in an order that lets a row be
 * filled with a handful of vector operations per four samples. */
typedef struct perlin_cell {
    float a0, a1, b0, b1;
    float r0, r1; /* the right column's terms: the next cell's a0, a1 */
} perlin_cell;

static inline float gradient_sign(uint32_t h, int bit)
{
    return (h >> bit) & 1u ? -1.0f : 1.0f;
}

typedef struct perlin_row {
    uint32_t row0, row1;   /* hashes of lattice rows iy and iy + 1 */
    float fy, fy1, v;      /* fy, fy - 1, fade(fy) */
    uint32_t period_x;
} perlin_row;

static inline void perlin_row_init(perlin_row *r, float y, uint32_t period_y, uint32_t period_x,
                                   uint32_t seed)
{
    float cy;
    int32_t iy = lattice_floor(y, &cy);
    r->fy = y - cy;
    r->fy1 = r->fy - 1.0f;
    r->v = fade(r->fy);
    r->row0 = hash_row(wrap(iy, period_y), seed);
    r->row1 = hash_row(wrap((int32_t)((int64_t)iy + 1 > INT32_MAX ? iy : iy + 1), period_y), seed);
    r->period_x = period_x;
}

/* One lattice column's y-interpolated terms: the coefficient of fx and the
 * constant, from the gradients at (x, iy) and (x, iy + 1). */
static inline void perlin_column(const perlin_row *r, int32_t x, float *k1, float *k0)
{
    uint32_t h0 = hash_cell(x, r->row0), h1 = hash_cell(x, r->row1);
    float gx0 = gradient_sign(h0, 31), gy0 = gradient_sign(h0, 30);
    float gx1 = gradient_sign(h1, 31), gy1 = gradient_sign(h1, 30);
    float c0 = gy0 * r->fy, c1 = gy1 * r->fy1;
    *k1 = gx0 + r->v * (gx1 - gx0);
    *k0 = c0 + r->v * (c1 - c0);
}

static inline void perlin_cell_finish(perlin_cell *c)
{
    c->b1 = c->r1;
    c->b0 = c->r0 - c->r1;
}

static inline void perlin_cell_init(perlin_cell *c, const perlin_row *r, int32_t ix)
{
    perlin_column(r, wrap(ix, r->period_x), &c->a1, &c->a0);
    perlin_column(r, wrap(ix == INT32_MAX ? ix : ix + 1, r->period_x), &c->r1, &c->r0);
    perlin_cell_finish(c);
}

/* The cell right of `prev` (cell ix): its left column is prev's right one,
 * the same values, so only one new column is hashed. */
static inline void perlin_cell_next(perlin_cell *c, const perlin_row *r, const perlin_cell *prev, int32_t ix)
{
    c->a1 = prev->r1;
    c->a0 = prev->r0;
    perlin_column(r, wrap(ix == INT32_MAX ? ix : ix + 1, r->period_x), &c->r1, &c->r0);
    perlin_cell_finish(c);
}

/* The noise before clamping: within [-1, 1] but for rounding. */
static inline float perlin_cell_eval_raw(const perlin_cell *c, float fx)
{
    float a = c->a0 + c->a1 * fx;
    float b = c->b0 + c->b1 * fx;
    float u = fx * fx * fx * (fx * (fx * 6.0f - 15.0f) + 10.0f);
    return a + u * (b - a);
}

static inline float perlin_cell_eval(const perlin_cell *c, float fx)
{
    return clamp1(perlin_cell_eval_raw(c, fx));
}

float geo_perlin2_periodic(float x, float y, uint32_t period_x, uint32_t period_y, uint32_t seed)
{
    perlin_row r;
    perlin_cell c;
    float cx;
    perlin_row_init(&r, y, period_y, period_x, seed);
    int32_t ix = lattice_floor(x, &cx);
    perlin_cell_init(&c, &r, ix);
    return perlin_cell_eval(&c, x - cx);
}

float geo_perlin2(float x, float y, uint32_t seed)
{
    return geo_perlin2_periodic(x, y, 0, 0, seed);
}

/* How a row kernel combines noise n into out[i]: stored as is, or shaped
 * and weighted by the octave's amplitude, then added (or stored, for the
 * first octave); the last octave also normalises and clamps the sum. */
enum { ROW_STORE = 0, ROW_ADD_SUM = 1, ROW_ADD_TURBULENCE = 2, ROW_ADD_RIDGED = 3 };

typedef struct row_mode {
    int mode;
    bool first, last;
    float amplitude, norm, lo;
} row_mode;

static inline float row_combine(const row_mode *m, float prev, float n)
{
    if (m->mode == ROW_STORE)
        return n;
    float v = n;
    if (m->mode == ROW_ADD_TURBULENCE)
        v = fabsf(n);
    else if (m->mode == ROW_ADD_RIDGED) {
        float r = 1.0f - fabsf(n);
        v = r * r;
    }
    float acc = m->first ? m->amplitude * v : prev + m->amplitude * v;
    if (m->last) {
        acc = acc * m->norm;
        acc = acc < m->lo ? m->lo : acc > 1.0f ? 1.0f : acc;
    }
    return acc;
}

/* One sample by the scalar path, keeping the cached cell up to date. */
static inline void row_scalar(const perlin_row *r, perlin_cell *c, int32_t *cell, float *cellf, float x0, float dx,
                              uint32_t k, const row_mode *m, float *out)
{
    float xs = x0 + (float)k * dx, cf;
    int32_t ix = lattice_floor(xs, &cf);
    if (ix != *cell) {
        if (*cell != INT32_MAX && ix == *cell + 1) {
            perlin_cell prev = *c;
            perlin_cell_next(c, r, &prev, ix);
        } else {
            perlin_cell_init(c, r, ix);
        }
        *cell = ix;
        *cellf = cf;
    }
    /* Octaves of a sum are not clamped one by one: the sum is, at the end. */
    float n = m->mode == ROW_STORE ? perlin_cell_eval(c, xs - cf) : perlin_cell_eval_raw(c, xs - cf);
    out[k] = row_combine(m, out[k], n);
}

#if defined(__SSE2__)
static inline __m128 select_ps(__m128 mask, __m128 a, __m128 b) /* mask ? a : b */
{
    return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}
#endif

/* The row kernel: four samples per step while the four lie in at most two
 * neighbouring cells (any cell at least 3 samples wide), else one by one. */
/* Inlined into each caller so that the mode is a constant there and the
 * per-group branches on it disappear. */
#if defined(__GNUC__)
#define GEO_ALWAYS_INLINE __attribute__((always_inline)) inline
#else
#define GEO_ALWAYS_INLINE inline
#endif
#if defined(__SSE2__)
/* Four noise samples n of one octave into dst by the row mode: stored
 * (clamped to [-1, 1]), or weighted and added to the octaves before, the
 * last octave normalising the sum. */
static GEO_ALWAYS_INLINE void octave_store4(const row_mode *m, __m128 n, float *dst)
{
    const __m128 one = _mm_set1_ps(1.0f), sign = _mm_set1_ps(-0.0f);
    if (m->mode == ROW_STORE) {
        _mm_storeu_ps(dst, _mm_min_ps(_mm_max_ps(n, _mm_set1_ps(-1.0f)), one));
        return;
    }
    __m128 v = n;
    if (m->mode == ROW_ADD_TURBULENCE)
        v = _mm_andnot_ps(sign, n);
    else if (m->mode == ROW_ADD_RIDGED) {
        __m128 rr = _mm_sub_ps(one, _mm_andnot_ps(sign, n));
        v = _mm_mul_ps(rr, rr);
    }
    __m128 acc = _mm_mul_ps(_mm_set1_ps(m->amplitude), v);
    if (!m->first)
        acc = _mm_add_ps(_mm_loadu_ps(dst), acc);
    if (m->last)
        acc = _mm_min_ps(_mm_max_ps(_mm_mul_ps(acc, _mm_set1_ps(m->norm)), _mm_set1_ps(m->lo)), one);
    _mm_storeu_ps(dst, acc);
}
#endif

static GEO_ALWAYS_INLINE void perlin_row_kernel(float x0, float dx, float y, uint32_t count, uint32_t period_x,
                                                uint32_t period_y, uint32_t seed, const row_mode *m, float *out)
{
    const int mode = m->mode;
    (void)mode; /* only the vector path branches on it directly */
    perlin_row r;
    perlin_cell c;
    perlin_row_init(&r, y, period_y, period_x, seed);
    float cellf;
    int32_t cell = lattice_floor(x0, &cellf);
    perlin_cell_init(&c, &r, cell);
    uint32_t i = 0;
#if defined(__SSE2__)
    if (dx > 0.0f && count <= (1u << 24)) {
        const __m128 one = _mm_set1_ps(1.0f);
        const __m128 six = _mm_set1_ps(6.0f), fifteen = _mm_set1_ps(15.0f), ten = _mm_set1_ps(10.0f);
        const __m128 vx0 = _mm_set1_ps(x0), vdx = _mm_set1_ps(dx);
        const __m128 four = _mm_set1_ps(4.0f);
        __m128 index = _mm_setr_ps(0.0f, 1.0f, 2.0f, 3.0f); /* exact integers below 2^24 */
        perlin_cell next = c;
        int32_t next_cell = cell;
        bool have_next = false;
        __m128 va0 = _mm_set1_ps(c.a0), va1 = _mm_set1_ps(c.a1);
        __m128 vb0 = _mm_set1_ps(c.b0), vb1 = _mm_set1_ps(c.b1), vcell = _mm_set1_ps(cellf);
        for (; i + 4 <= count; i += 4, index = _mm_add_ps(index, four)) {
            __m128 x = _mm_add_ps(vx0, _mm_mul_ps(index, vdx));
            __m128 fx = _mm_sub_ps(x, vcell);
            __m128 beyond = _mm_cmpge_ps(fx, one);
            int beyond_mask = _mm_movemask_ps(beyond);
            __m128 a0 = va0, a1 = va1, b0 = vb0, b1 = vb1;
            if (beyond_mask) {
                /* Some lanes are in the next cell: blend its coefficients in. */
                if (cell == INT32_MAX)
                    goto scalar_group;
                if (!have_next || next_cell != cell + 1) {
                    next_cell = cell + 1;
                    perlin_cell_next(&next, &r, &c, next_cell);
                    have_next = true;
                }
                __m128 ncell = _mm_set1_ps((float)next_cell);
                __m128 fxn = _mm_sub_ps(x, ncell);
                if (_mm_movemask_ps(_mm_cmplt_ps(fxn, one)) != 0xF)
                    goto scalar_group;
                a0 = select_ps(beyond, _mm_set1_ps(next.a0), va0);
                a1 = select_ps(beyond, _mm_set1_ps(next.a1), va1);
                b0 = select_ps(beyond, _mm_set1_ps(next.b0), vb0);
                b1 = select_ps(beyond, _mm_set1_ps(next.b1), vb1);
                fx = select_ps(beyond, fxn, fx);
            }
            {
                __m128 a = _mm_add_ps(a0, _mm_mul_ps(a1, fx));
                __m128 b = _mm_add_ps(b0, _mm_mul_ps(b1, fx));
                __m128 u = _mm_mul_ps(_mm_mul_ps(_mm_mul_ps(fx, fx), fx),
                                      _mm_add_ps(_mm_mul_ps(fx, _mm_sub_ps(_mm_mul_ps(fx, six), fifteen)), ten));
                __m128 n = _mm_add_ps(a, _mm_mul_ps(u, _mm_sub_ps(b, a)));
                octave_store4(m, n, out + i);
            }
            if (beyond_mask & 8) { /* the last lane moved on: so does the cache */
                cell = next_cell;
                cellf = (float)next_cell;
                c = next;
                have_next = false;
                va0 = _mm_set1_ps(c.a0);
                va1 = _mm_set1_ps(c.a1);
                vb0 = _mm_set1_ps(c.b0);
                vb1 = _mm_set1_ps(c.b1);
                vcell = _mm_set1_ps(cellf);
            }
            continue;
        scalar_group:
            for (uint32_t k = i; k < i + 4; k++)
                row_scalar(&r, &c, &cell, &cellf, x0, dx, k, m, out);
            have_next = false;
            va0 = _mm_set1_ps(c.a0);
            va1 = _mm_set1_ps(c.a1);
            vb0 = _mm_set1_ps(c.b0);
            vb1 = _mm_set1_ps(c.b1);
            vcell = _mm_set1_ps(cellf);
        }
    }
#endif
    for (; i < count; i++)
        row_scalar(&r, &c, &cell, &cellf, x0, dx, i, m, out);
}

void geo_perlin2_row(float x0, float dx, float y, uint32_t count, uint32_t period_x,
                     uint32_t period_y, uint32_t seed, float *out)
{
    const row_mode m = {ROW_STORE, true, false, 1.0f, 1.0f, -1.0f};
    perlin_row_kernel(x0, dx, y, count, period_x, period_y, seed, &m, out);
}

/* ---- 3D Perlin (Perlin 2002, 12 edge gradients) ------------------------- */

/* 1 / 1.036324: the largest value of sum_i w_i max_g |g . d_i| over the cell
 * (each corner taking its best edge gradient), from a dense search of the
 * cell; the maximum is not at the centre (where it is 1) but off-axis. */
#define GEO_PERLIN3_SCALE 0.96494f

static inline float grad3(uint32_t h, float x, float y, float z)
{
    /* Perlin's reference selection: 12 edge directions, 4 of them doubled. */
    uint32_t k = h >> 28;
    float u = k < 8 ? x : y;
    float v = k < 4 ? y : (k == 12 || k == 14) ? x : z;
    return ((k & 1) ? -u : u) + ((k & 2) ? -v : v);
}

static inline float lerp(float t, float a, float b)
{
    return a + t * (b - a);
}

float geo_perlin3(float x, float y, float z, uint32_t seed)
{
    float cx, cy, cz;
    int32_t ix = lattice_floor(x, &cx), iy = lattice_floor(y, &cy), iz = lattice_floor(z, &cz);
    float fx = x - cx, fy = y - cy, fz = z - cz;
    float u = fade(fx), v = fade(fy), w = fade(fz);
    uint32_t base = mix32(seed ^ 0x3C6EF372u);
    uint32_t zr0 = mix32((uint32_t)iz * 0x9E3779B1u ^ base), zr1 = mix32((uint32_t)(iz + 1) * 0x9E3779B1u ^ base);
    uint32_t h[8];
    for (int k = 0; k < 8; k++) {
        uint32_t zr = (k & 4) ? zr1 : zr0;
        int32_t yy = iy + ((k >> 1) & 1), xx = ix + (k & 1);
        h[k] = mix32((uint32_t)xx * 0x27D4EB2Fu + mix32((uint32_t)yy * 0x165667B1u + zr));
    }
    float fx1 = fx - 1.0f, fy1 = fy - 1.0f, fz1 = fz - 1.0f;
    float x00 = lerp(u, grad3(h[0], fx, fy, fz), grad3(h[1], fx1, fy, fz));
    float x10 = lerp(u, grad3(h[2], fx, fy1, fz), grad3(h[3], fx1, fy1, fz));
    float x01 = lerp(u, grad3(h[4], fx, fy, fz1), grad3(h[5], fx1, fy, fz1));
    float x11 = lerp(u, grad3(h[6], fx, fy1, fz1), grad3(h[7], fx1, fy1, fz1));
    float n = lerp(w, lerp(v, x00, x10), lerp(v, x01, x11));
    return clamp1(n * GEO_PERLIN3_SCALE);
}

/* ---- simplex noise (Gustavsson's formulation) --------------------------- */

/* 1 / max of the kernel sum with every corner's gradient chosen to maximise
 * it, found by a dense search over the simplex (see tests/test_noise.c). */
#define GEO_SIMPLEX2_SCALE 51.1683f /* 1 / 0.0195433 */
#define GEO_SIMPLEX3_SCALE 32.6977f /* 1 / 0.0305832 */

static inline float grad2s(uint32_t h, float x, float y)
{
    /* 8 directions: the diagonals and the axes. */
    switch (h >> 29) {
    case 0: return x + y;
    case 1: return -x + y;
    case 2: return x - y;
    case 3: return -x - y;
    case 4: return x + x;
    case 5: return -x - x;
    case 6: return y + y;
    default: return -y - y;
    }
}

float geo_simplex2(float x, float y, uint32_t seed)
{
    const float F2 = 0.36602540378443865f; /* (sqrt(3) - 1) / 2 */
    const float G2 = 0.21132486540518713f; /* (3 - sqrt(3)) / 6 */
    float s = (x + y) * F2;
    float ci, cj;
    int32_t i = lattice_floor(x + s, &ci), j = lattice_floor(y + s, &cj);
    float t = (ci + cj) * G2;
    float x0 = x - (ci - t), y0 = y - (cj - t);
    int32_t i1 = x0 > y0 ? 1 : 0, j1 = 1 - i1;
    float x1 = x0 - (float)i1 + G2, y1 = y0 - (float)j1 + G2;
    float x2 = x0 - 1.0f + 2.0f * G2, y2 = y0 - 1.0f + 2.0f * G2;
    uint32_t r0 = hash_row(j, seed), r1 = hash_row(j + j1, seed), r2 = hash_row(j + 1, seed);
    float n = 0.0f;
    float t0 = 0.5f - x0 * x0 - y0 * y0;
    if (t0 > 0.0f) {
        t0 *= t0;
        n += t0 * t0 * grad2s(hash_cell(i, r0), x0, y0);
    }
    float t1 = 0.5f - x1 * x1 - y1 * y1;
    if (t1 > 0.0f) {
        t1 *= t1;
        n += t1 * t1 * grad2s(hash_cell(i + i1, r1), x1, y1);
    }
    float t2 = 0.5f - x2 * x2 - y2 * y2;
    if (t2 > 0.0f) {
        t2 *= t2;
        n += t2 * t2 * grad2s(hash_cell(i + 1, r2), x2, y2);
    }
    return clamp1(n * GEO_SIMPLEX2_SCALE);
}

float geo_simplex3(float x, float y, float z, uint32_t seed)
{
    const float F3 = 1.0f / 3.0f, G3 = 1.0f / 6.0f;
    float s = (x + y + z) * F3;
    float ci, cj, ck;
    int32_t i = lattice_floor(x + s, &ci), j = lattice_floor(y + s, &cj), k = lattice_floor(z + s, &ck);
    float t = (ci + cj + ck) * G3;
    float d[4][3];
    d[0][0] = x - (ci - t);
    d[0][1] = y - (cj - t);
    d[0][2] = z - (ck - t);
    int o1[3], o2[3];
    float X = d[0][0], Y = d[0][1], Z = d[0][2];
    if (X >= Y) {
        if (Y >= Z) { o1[0] = 1; o1[1] = 0; o1[2] = 0; o2[0] = 1; o2[1] = 1; o2[2] = 0; }
        else if (X >= Z) { o1[0] = 1; o1[1] = 0; o1[2] = 0; o2[0] = 1; o2[1] = 0; o2[2] = 1; }
        else { o1[0] = 0; o1[1] = 0; o1[2] = 1; o2[0] = 1; o2[1] = 0; o2[2] = 1; }
    } else {
        if (Y < Z) { o1[0] = 0; o1[1] = 0; o1[2] = 1; o2[0] = 0; o2[1] = 1; o2[2] = 1; }
        else if (X < Z) { o1[0] = 0; o1[1] = 1; o1[2] = 0; o2[0] = 0; o2[1] = 1; o2[2] = 1; }
        else { o1[0] = 0; o1[1] = 1; o1[2] = 0; o2[0] = 1; o2[1] = 1; o2[2] = 0; }
    }
    int off[4][3] = {{0, 0, 0}, {o1[0], o1[1], o1[2]}, {o2[0], o2[1], o2[2]}, {1, 1, 1}};
    for (int c = 1; c < 4; c++)
        for (int a = 0; a < 3; a++)
            d[c][a] = d[0][a] - (float)off[c][a] + (float)c * G3;
    uint32_t base = mix32(seed ^ 0xBB67AE85u);
    float n = 0.0f;
    for (int c = 0; c < 4; c++) {
        float tc = 0.6f - d[c][0] * d[c][0] - d[c][1] * d[c][1] - d[c][2] * d[c][2];
        if (tc <= 0.0f)
            continue;
        uint32_t h = mix32((uint32_t)(i + off[c][0]) * 0x27D4EB2Fu +
                           mix32((uint32_t)(j + off[c][1]) * 0x165667B1u +
                                 mix32((uint32_t)(k + off[c][2]) * 0x9E3779B1u ^ base)));
        tc *= tc;
        n += tc * tc * grad3(h, d[c][0], d[c][1], d[c][2]);
    }
    return clamp1(n * GEO_SIMPLEX3_SCALE);
}

/* ---- fractal sums ------------------------------------------------------- */

geo_fbm_options geo_fbm_options_default(void)
{
    geo_fbm_options o;
    memset(&o, 0, sizeof o);
    o.octaves = 6;
    o.lacunarity = 2.0f;
    o.gain = 0.5f;
    return o;
}

geo_status geo_fbm_options_resolve(const geo_fbm_options *options, geo_fbm_options *out)
{
    geo_fbm_options o = options ? *options : geo_fbm_options_default();
    if (o.octaves == 0)
        o.octaves = 6;
    if (o.lacunarity == 0.0f)
        o.lacunarity = 2.0f;
    if (o.gain == 0.0f)
        o.gain = 0.5f;
    if (o.octaves > 24)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "fbm: %u octaves (at most 24)", o.octaves);
    if (!(o.lacunarity >= 1.0f && o.lacunarity <= 16.0f))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "fbm: lacunarity %g outside [1, 16]", (double)o.lacunarity);
    if (!(o.gain > 0.0f && o.gain <= 1.0f))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "fbm: gain %g outside (0, 1]", (double)o.gain);
    if ((unsigned)o.kind > GEO_FBM_TURBULENCE || (unsigned)o.basis > GEO_NOISE_SIMPLEX)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "fbm: unknown kind or basis");
    if (o.period) {
        if (o.basis != GEO_NOISE_PERLIN)
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "fbm: a periodic sum needs the Perlin basis");
        if (o.lacunarity != floorf(o.lacunarity))
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "fbm: a periodic sum needs an integer lacunarity, got %g",
                            (double)o.lacunarity);
        double top = (double)o.period * pow((double)o.lacunarity, (double)(o.octaves - 1));
        if (top > 1073741824.0)
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "fbm: period %u x lacunarity^%u overflows",
                            o.period, o.octaves - 1);
    }
    *out = o;
    return GEO_OK;
}

/* Seeded per-octave lattice seed and sub-cell offset in [1/8, 7/8). */
static inline void octave_setup(uint32_t seed, uint32_t k, uint32_t *octave_seed, float *ox, float *oy)
{
    uint32_t h = mix32(seed + 0x9E3779B9u * (k + 1));
    *octave_seed = h;
    uint32_t hx = mix32(h ^ 0x85EBCA6Bu), hy = mix32(h ^ 0xC2B2AE35u);
    *ox = 0.125f + (float)(hx >> 8) * (0.75f / 16777216.0f);
    *oy = 0.125f + (float)(hy >> 8) * (0.75f / 16777216.0f);
}

float geo_fbm2(float x, float y, const geo_fbm_options *options, uint32_t seed)
{
    float out, scratch;
    if (geo_fbm2_row(x, 0.0f, y, 1, options, seed, &out, &scratch) != GEO_OK)
        return 0.0f;
    return out;
}

geo_status geo_fbm2_row(float x0, float dx, float y, uint32_t count, const geo_fbm_options *options,
                        uint32_t seed, float *out, float *scratch)
{
    geo_fbm_options o;
    geo_status s = geo_fbm_options_resolve(options, &o);
    if (s)
        return s;
    const int mode = o.kind == GEO_FBM_TURBULENCE ? ROW_ADD_TURBULENCE
                     : o.kind == GEO_FBM_RIDGED   ? ROW_ADD_RIDGED
                                                  : ROW_ADD_SUM;
    float total = 0.0f, a = 1.0f;
    for (uint32_t k = 0; k < o.octaves; k++, a *= o.gain)
        total += a;
    row_mode m = {mode, true, false, 1.0f, 1.0f / total, o.kind == GEO_FBM_SUM ? -1.0f : 0.0f};
    if (o.octaves == 1 && o.kind == GEO_FBM_SUM)
        m.mode = ROW_STORE; /* plain noise, bit-identical to geo_perlin2 / geo_simplex2 */
    float frequency = 1.0f;
    uint32_t period = o.period;
    for (uint32_t k = 0; k < o.octaves; k++) {
        uint32_t ks;
        float ox, oy;
        octave_setup(seed, k, &ks, &ox, &oy);
        if (o.no_octave_offsets) {
            ox = oy = 0.0f;
            ks = seed;
        }
        m.first = k == 0;
        m.last = k + 1 == o.octaves;
        float xs = x0 * frequency + ox, ys = y * frequency + oy, step = dx * frequency;
        if (o.basis == GEO_NOISE_PERLIN) {
            /* Separate calls per mode, so each inlined kernel has its mode constant. */
            /* Constant mode, first and last in every inlined kernel, so no
             * per-sample branch remains on them. */
#define GEO_OCTAVE(MODE, FIRST, LAST)                                                               \
    do {                                                                                            \
        const row_mode c = {MODE, FIRST, LAST, m.amplitude, m.norm, m.lo};                          \
        perlin_row_kernel(xs, step, ys, count, period, period, ks, &c, out);                        \
    } while (0)
#define GEO_OCTAVE_MODE(MODE)                                                                       \
    do {                                                                                            \
        if (m.first && m.last)                                                                      \
            GEO_OCTAVE(MODE, true, true);                                                           \
        else if (m.first)                                                                           \
            GEO_OCTAVE(MODE, true, false);                                                          \
        else if (m.last)                                                                            \
            GEO_OCTAVE(MODE, false, true);                                                          \
        else                                                                                        \
            GEO_OCTAVE(MODE, false, false);                                                         \
    } while (0)
            if (m.mode == ROW_STORE)
                GEO_OCTAVE(ROW_STORE, true, false);
            else if (mode == ROW_ADD_SUM)
                GEO_OCTAVE_MODE(ROW_ADD_SUM);
            else if (mode == ROW_ADD_TURBULENCE)
                GEO_OCTAVE_MODE(ROW_ADD_TURBULENCE);
            else
                GEO_OCTAVE_MODE(ROW_ADD_RIDGED);
#undef GEO_OCTAVE_MODE
#undef GEO_OCTAVE
        } else {
            for (uint32_t i = 0; i < count; i++)
                scratch[i] = geo_simplex2(xs + (float)i * step, ys, ks);
            for (uint32_t i = 0; i < count; i++)
                out[i] = row_combine(&m, out[i], scratch[i]);
        }
        m.amplitude *= o.gain;
        frequency *= o.lacunarity;
        period *= (uint32_t)o.lacunarity;
    }
    return GEO_OK;
}

/* ---- fractal sums over a grid -------------------------------------------
 *
 * A grid's rows all sample the same x coordinates, so everything that
 * depends on x alone is computed once per octave and reused by every row:
 * each sample's fractional position fx and fade u(fx), the lattice cells
 * the row crosses ("runs" of samples in one cell) and the column factors of
 * their hashes. A row then costs, per octave, one column hash per cell and
 * a few vector operations per four samples, which the compiler cannot
 * derive from the row kernel because it does not know the rows agree.
 * The arithmetic per sample is the row kernel's, operation for operation,
 * so the grid equals geo_fbm2_row row by row, bit for bit. */

typedef struct grid_run {
    int32_t col0, col1; /* the cell's (wrapped) left and right lattice columns */
    bool shares_left;   /* col0 is the previous run's col1: its terms are reused */
} grid_run;

typedef struct grid_segment {
    uint32_t group_begin, group_end; /* groups of four samples */
    uint32_t run[4];                 /* each lane's run; all equal on a uniform segment */
    bool uniform;
} grid_segment;

typedef struct grid_octave {
    float *fx, *u; /* per sample, padded to whole groups */
    grid_run *runs;
    grid_segment *segments;
    uint32_t run_count, segment_count;
    uint32_t seed, period;
    float oy, frequency, amplitude;
} grid_octave;

static void grid_octave_plan(grid_octave *g, float xs0, float step, uint32_t count, uint32_t padded)
{
    int32_t prev_ix = 0;
    uint32_t runs = 0, segments = 0;
    uint32_t lane[4] = {0, 0, 0, 0};
    for (uint32_t i = 0; i < padded; i++) {
        /* The padding lanes repeat the last sample, so they stay in its cell. */
        float xs = xs0 + (float)(i < count ? i : count - 1) * step, cf;
        int32_t ix = lattice_floor(xs, &cf);
        float fx = xs - cf;
        g->fx[i] = fx;
        g->u[i] = fx * fx * fx * (fx * (fx * 6.0f - 15.0f) + 10.0f);
        if (i == 0 || ix != prev_ix) {
            grid_run *r = &g->runs[runs];
            r->col0 = wrap(ix, g->period);
            r->col1 = wrap(ix == INT32_MAX ? ix : ix + 1, g->period);
            r->shares_left = runs > 0 && (int64_t)ix == (int64_t)prev_ix + 1;
            runs++;
            prev_ix = ix;
        }
        lane[i & 3] = runs - 1;
        if ((i & 3) != 3)
            continue;
        /* Segments: maximal stretches of groups whose four lanes share one
         * run, and single groups that straddle runs. */
        const uint32_t gi = i / 4;
        const bool uniform = lane[0] == lane[3];
        grid_segment *last = segments ? &g->segments[segments - 1] : NULL;
        if (uniform && last && last->uniform && last->run[0] == lane[0]) {
            last->group_end = gi + 1;
            continue;
        }
        grid_segment *s = &g->segments[segments++];
        s->group_begin = gi;
        s->group_end = gi + 1;
        s->uniform = uniform;
        memcpy(s->run, lane, sizeof lane);
    }
    g->run_count = runs;
    g->segment_count = segments;
}

/* The cell coefficients (a0, a1, b0, b1) of every run of one octave in one row. */
static void grid_row_cells(const grid_octave *g, const perlin_row *r, float *cells)
{
    float k1 = 0.0f, k0 = 0.0f;
    for (uint32_t i = 0; i < g->run_count; i++) {
        const grid_run *run = &g->runs[i];
        float a1, a0, r1, r0;
        if (run->shares_left) {
            a1 = k1;
            a0 = k0;
        } else {
            perlin_column(r, run->col0, &a1, &a0);
        }
        perlin_column(r, run->col1, &r1, &r0);
        k1 = r1;
        k0 = r0;
        float *c = cells + 4 * (size_t)i;
        c[0] = a0;
        c[1] = a1;
        c[2] = r0 - r1; /* b0, as perlin_cell_finish */
        c[3] = r1;
    }
}

static GEO_ALWAYS_INLINE void grid_row_eval(const grid_octave *g, const float *cells, const row_mode *m,
                                            uint32_t count, float *out)
{
#if defined(__SSE2__)
    const uint32_t full = count / 4;
    for (uint32_t si = 0; si < g->segment_count; si++) {
        const grid_segment *s = &g->segments[si];
        __m128 a0, a1, b0, b1;
        if (s->uniform) {
            __m128 c = _mm_loadu_ps(cells + 4 * (size_t)s->run[0]);
            a0 = _mm_shuffle_ps(c, c, 0x00);
            a1 = _mm_shuffle_ps(c, c, 0x55);
            b0 = _mm_shuffle_ps(c, c, 0xAA);
            b1 = _mm_shuffle_ps(c, c, 0xFF);
        } else {
            const float *c0 = cells + 4 * (size_t)s->run[0], *c1 = cells + 4 * (size_t)s->run[1];
            const float *c2 = cells + 4 * (size_t)s->run[2], *c3 = cells + 4 * (size_t)s->run[3];
            a0 = _mm_setr_ps(c0[0], c1[0], c2[0], c3[0]);
            a1 = _mm_setr_ps(c0[1], c1[1], c2[1], c3[1]);
            b0 = _mm_setr_ps(c0[2], c1[2], c2[2], c3[2]);
            b1 = _mm_setr_ps(c0[3], c1[3], c2[3], c3[3]);
        }
        for (uint32_t gi = s->group_begin; gi < s->group_end; gi++) {
            const uint32_t i = gi * 4;
            __m128 fx = _mm_loadu_ps(g->fx + i), u = _mm_loadu_ps(g->u + i);
            __m128 a = _mm_add_ps(a0, _mm_mul_ps(a1, fx));
            __m128 b = _mm_add_ps(b0, _mm_mul_ps(b1, fx));
            __m128 n = _mm_add_ps(a, _mm_mul_ps(u, _mm_sub_ps(b, a)));
            float tail[4];
            float *dst = gi < full ? out + i : tail;
            if (gi >= full) {
                memset(tail, 0, sizeof tail);
                for (uint32_t k = i; k < count; k++)
                    tail[k - i] = out[k];
            }
            octave_store4(m, n, dst);
            if (gi >= full)
                for (uint32_t k = i; k < count; k++)
                    out[k] = tail[k - i];
        }
    }
#else
    for (uint32_t si = 0; si < g->segment_count; si++) {
        const grid_segment *s = &g->segments[si];
        for (uint32_t gi = s->group_begin; gi < s->group_end; gi++)
            for (uint32_t k = 0; k < 4 && gi * 4 + k < count; k++) {
                const uint32_t i = gi * 4 + k;
                const float *c = cells + 4 * (size_t)s->run[k];
                float fx = g->fx[i], a = c[0] + c[1] * fx, b = c[2] + c[3] * fx;
                float n = a + g->u[i] * (b - a);
                out[i] = row_combine(m, out[i], m->mode == ROW_STORE ? clamp1(n) : n);
            }
    }
#endif
}

/* One octave over one row, with the mode, first and last flags constant in
 * each inlined copy of the evaluation loop. */
static void grid_row_octave(const grid_octave *g, const float *cells, const row_mode *m, uint32_t count,
                            float *out)
{
#define GEO_GRID(MODE, FIRST, LAST)                                                                 \
    do {                                                                                            \
        const row_mode c = {MODE, FIRST, LAST, m->amplitude, m->norm, m->lo};                       \
        grid_row_eval(g, cells, &c, count, out);                                                    \
    } while (0)
#define GEO_GRID_MODE(MODE)                                                                         \
    do {                                                                                            \
        if (m->first && m->last)                                                                    \
            GEO_GRID(MODE, true, true);                                                             \
        else if (m->first)                                                                          \
            GEO_GRID(MODE, true, false);                                                            \
        else if (m->last)                                                                           \
            GEO_GRID(MODE, false, true);                                                            \
        else                                                                                        \
            GEO_GRID(MODE, false, false);                                                           \
    } while (0)
    if (m->mode == ROW_STORE)
        GEO_GRID(ROW_STORE, true, false);
    else if (m->mode == ROW_ADD_SUM)
        GEO_GRID_MODE(ROW_ADD_SUM);
    else if (m->mode == ROW_ADD_TURBULENCE)
        GEO_GRID_MODE(ROW_ADD_TURBULENCE);
    else
        GEO_GRID_MODE(ROW_ADD_RIDGED);
#undef GEO_GRID_MODE
#undef GEO_GRID
}

/* The grid runs in bands of GRID_BAND rows, a piece each on the worker
 * pool: every row depends only on its own y = y0 + j * dy and on the
 * octave plans (made once, read by all), so a band gives the same bits on
 * any thread, and the band height is a constant, never the thread count.
 * Each band allocates its own row scratch. */
#define GRID_BAND 8u

typedef struct grid_job {
    const geo_allocator *allocator;
    float x0, dx, y0, dy;
    uint32_t width, height;
    const geo_fbm_options *o;
    uint32_t seed;
    float *out;
    size_t stride;
    /* the Perlin plan; NULL: row by row (simplex, or rows the plan does not cover) */
    const grid_octave *oct;
    row_mode mode;
    uint32_t padded;
} grid_job;

static geo_status grid_band(void *ctx, uint64_t piece)
{
    const grid_job *jb = ctx;
    const uint32_t j0 = (uint32_t)piece * GRID_BAND;
    const uint32_t j1 = jb->height - j0 < GRID_BAND ? jb->height : j0 + GRID_BAND;
    const geo_fbm_options *o = jb->o;
    geo_status s = GEO_OK;
    if (!jb->oct) {
        float *scratch = geo_alloc(jb->allocator, geo_array_bytes(jb->width, sizeof(float)));
        if (!scratch)
            return geo_fail_oom();
        for (uint32_t j = j0; j < j1 && !s; j++)
            s = geo_fbm2_row(jb->x0, jb->dx, jb->y0 + (float)j * jb->dy, jb->width, o, jb->seed,
                             jb->out + (size_t)j * jb->stride, scratch);
        geo_free(jb->allocator, scratch, (size_t)jb->width * sizeof(float));
        return s;
    }
    const size_t cell_bytes = 4 * (size_t)jb->padded * sizeof(float);
    float *cells = geo_alloc(jb->allocator, cell_bytes);
    if (!cells)
        return geo_fail_oom();
    row_mode m = jb->mode;
    for (uint32_t j = j0; j < j1; j++) {
        const float y = jb->y0 + (float)j * jb->dy;
        float *row = jb->out + (size_t)j * jb->stride;
        for (uint32_t k = 0; k < o->octaves; k++) {
            const grid_octave *g = &jb->oct[k];
            perlin_row r;
            perlin_row_init(&r, y * g->frequency + g->oy, g->period, g->period, g->seed);
            grid_row_cells(g, &r, cells);
            m.first = k == 0;
            m.last = k + 1 == o->octaves;
            m.amplitude = g->amplitude;
            grid_row_octave(g, cells, &m, jb->width, row);
        }
    }
    geo_free(jb->allocator, cells, cell_bytes);
    return GEO_OK;
}

geo_status geo_fbm2_grid(const geo_allocator *allocator, float x0, float dx, float y0, float dy, uint32_t width,
                         uint32_t height, const geo_fbm_options *options, uint32_t seed, float *out, size_t stride)
{
    return geo_fbm2_grid_threads(allocator, x0, dx, y0, dy, width, height, options, seed, out, stride, 1);
}

geo_status geo_fbm2_grid_threads(const geo_allocator *allocator, float x0, float dx, float y0, float dy,
                                 uint32_t width, uint32_t height, const geo_fbm_options *options, uint32_t seed,
                                 float *out, size_t stride, uint32_t threads)
{
    geo_fbm_options o;
    geo_status s = geo_fbm_options_resolve(options, &o);
    if (s)
        return s;
    if (width == 0 || height == 0)
        return GEO_OK;
    if (stride < width)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "fbm grid: stride %zu below the width %u", stride, width);
    if (o.basis != GEO_NOISE_PERLIN || !(dx > 0.0f) || width > (1u << 24)) {
        /* Simplex, or rows that the plan does not cover: row by row. */
        grid_job jb = {allocator, x0, dx, y0, dy, width, height, &o, seed, out, stride, NULL, {0}, 0};
        return geo_parallel_for(threads, allocator, (height + GRID_BAND - 1) / GRID_BAND, grid_band, &jb);
    }
    const uint32_t padded = (width + 3u) & ~3u, groups = padded / 4;
    /* Per octave: fx and u (2 floats a sample), a run per sample and a
     * segment per group at most; one row of cells. */
    const size_t per_octave = 2 * (size_t)padded * sizeof(float) + (size_t)padded * sizeof(grid_run) +
                              (size_t)groups * sizeof(grid_segment);
    const size_t bytes = o.octaves * (per_octave + sizeof(grid_octave));
    char *block = geo_alloc(allocator, bytes);
    if (!block)
        return geo_fail_oom();
    /* Carved in order of decreasing alignment: floats and structs of ints. */
    grid_octave *oct = (grid_octave *)(void *)block;
    char *p = block + o.octaves * sizeof(grid_octave);

    const int mode = o.kind == GEO_FBM_TURBULENCE ? ROW_ADD_TURBULENCE
                     : o.kind == GEO_FBM_RIDGED   ? ROW_ADD_RIDGED
                                                  : ROW_ADD_SUM;
    float total = 0.0f, a = 1.0f;
    for (uint32_t k = 0; k < o.octaves; k++, a *= o.gain)
        total += a;
    row_mode m = {mode, true, false, 1.0f, 1.0f / total, o.kind == GEO_FBM_SUM ? -1.0f : 0.0f};
    if (o.octaves == 1 && o.kind == GEO_FBM_SUM)
        m.mode = ROW_STORE;
    float frequency = 1.0f, amplitude = 1.0f;
    uint32_t period = o.period;
    for (uint32_t k = 0; k < o.octaves; k++) {
        grid_octave *g = &oct[k];
        g->fx = (float *)(void *)p;
        p += (size_t)padded * sizeof(float);
        g->u = (float *)(void *)p;
        p += (size_t)padded * sizeof(float);
        g->runs = (grid_run *)(void *)p;
        p += (size_t)padded * sizeof(grid_run);
        g->segments = (grid_segment *)(void *)p;
        p += (size_t)groups * sizeof(grid_segment);
        float ox, oy;
        octave_setup(seed, k, &g->seed, &ox, &oy);
        if (o.no_octave_offsets) {
            ox = oy = 0.0f;
            g->seed = seed;
        }
        g->oy = oy;
        g->frequency = frequency;
        g->amplitude = amplitude;
        g->period = period;
        grid_octave_plan(g, x0 * frequency + ox, dx * frequency, width, padded);
        amplitude *= o.gain;
        frequency *= o.lacunarity;
        period *= (uint32_t)o.lacunarity;
    }
    grid_job jb = {allocator, x0, dx, y0, dy, width, height, &o, seed, out, stride, oct, m, padded};
    s = geo_parallel_for(threads, allocator, (height + GRID_BAND - 1) / GRID_BAND, grid_band, &jb);
    geo_free(allocator, block, bytes);
    return s;
}
