/* The grid of a bicubic patch by row-wise forward differencing (§8.14):
 * all columns stepped down the rows at once in float, restarted from the
 * exact polynomial every few rows, with an AVX kernel for small grids; the
 * border evaluated exactly by an orientation-independent expression, so
 * neighbouring patches get bit-identical shared edges. */
#include <math.h>
#include <string.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#if defined(__GNUC__)
#include <immintrin.h>
#endif
#endif

#include "geo/patch.h"
#include "internal/error.h"
#include "internal/patch.h"

/* Rows between restarts from the exact polynomial. Within a block each
 * column accumulates in float only its offset from the block's first row,
 * which grows to about rows/n of the patch's size, so the rounding stays a
 * few ulps of that offset per row: blocks of n/16 rows (64 to 256) keep the
 * drift near 4 float ulps of the extent at any n while long blocks amortise
 * the restarts. */
static uint32_t fd_rows_per_block(uint32_t n)
{
    uint32_t k = n / 16;
    return k < 64 ? 64 : k > 256 ? 256 : k;
}

/* Cubic Bernstein weights at t/n in float, computed from t and n - t alike,
 * so that the weights at n - t are exactly those at t in reverse order. */
static void bernstein_weights_f(uint32_t t, uint32_t n, float w[4])
{
    float inv = 1.0f / (float)n, u = (float)t * inv, s = (float)(n - t) * inv;
    float uu = u * u, ss = s * s;
    w[0] = ss * s;
    w[1] = 3.0f * (u * ss);
    w[2] = 3.0f * (s * uu);
    w[3] = uu * u;
}

/* A border point's weights regrouped by the curve's symmetry: halved sums
 * and differences of the outer (w0, w3) and inner (w1, w2) pairs. At n - t
 * the sums are the same and the differences change sign, exactly, since
 * the weights there are those at t reversed. */
static void border_weights(const float w[4], float b[4])
{
    b[0] = 0.5f * (w[0] + w[3]);
    b[1] = 0.5f * (w[1] + w[2]);
    b[2] = 0.5f * (w[0] - w[3]);
    b[3] = 0.5f * (w[1] - w[2]);
}

static void weight_table_init(weight_table *t, uint32_t n)
{
    t->n = n;
    t->filled = n < FD_WEIGHT_TABLE;
    if (t->filled)
        for (uint32_t i = 0; i <= n; i++) {
            float b[4];
            bernstein_weights_f(i, n, t->w[i]);
            border_weights(t->w[i], b);
            for (int a = 0; a < 16; a++) {
                t->splat[i][a] = t->w[i][a / 4];
                t->border[i][a] = b[a / 4];
            }
        }
}

static const float *weights_at(const weight_table *t, uint32_t i, float scratch[4])
{
    if (t->filled)
        return t->w[i];
    bernstein_weights_f(i, t->n, scratch);
    return scratch;
}

#if defined(__SSE2__)
/* The splatted weights at i (scratch holds 16 floats, 16-byte aligned). */
static const float *splat_at(const weight_table *t, uint32_t i, float *scratch)
{
    if (t->filled)
        return t->splat[i];
    float w[4];
    bernstein_weights_f(i, t->n, w);
    for (int a = 0; a < 16; a++)
        scratch[a] = w[a / 4];
    return scratch;
}

/* The splatted border weights at i (scratch as for splat_at). */
static const float *border_splat_at(const weight_table *t, uint32_t i, float *scratch)
{
    if (t->filled)
        return t->border[i];
    float w[4], b[4];
    bernstein_weights_f(i, t->n, w);
    border_weights(w, b);
    for (int a = 0; a < 16; a++)
        scratch[a] = b[a / 4];
    return scratch;
}
#endif

void geo_fd_plan_init(fd_plan *plan, uint32_t nu, uint32_t nv)
{
#if defined(__SSE2__) && defined(__GNUC__)
    plan->avx = __builtin_cpu_supports("avx");
#else
    plan->avx = false;
#endif
    weight_table_init(&plan->wu, nu);
    plan->wv = &plan->wu;
    if (nv != nu) {
        weight_table_init(&plan->wv_own, nv);
        plan->wv = &plan->wv_own;
    }
}

/* The patch as sum_a B_a(u) Q_a(v) with the four control curves
 * Q_a(v) = sum_b B_b(v) P_ab in power form, side by side:
 * c[p][a * 3 + xyz] is the coefficient of v^p of Q_a. */
static void patch_control_curves(const double *cp, double c[4][12])
{
    double p[4][12];
    for (int a = 0; a < 4; a++)
        for (int b = 0; b < 4; b++)
            memcpy(&p[b][a * 3], cp + (a * 4 + b) * 3, 3 * sizeof(double));
    for (int l = 0; l < 12; l++) {
        c[0][l] = p[0][l];
        c[1][l] = 3 * (p[1][l] - p[0][l]);
        c[2][l] = 3 * (p[2][l] - 2 * p[1][l] + p[0][l]);
        c[3][l] = p[3][l] - 3 * (p[2][l] - p[1][l]) - p[0][l];
    }
}

/* The state of a block: per control curve a, its value and differences
 * Δ, Δ², Δ³ in v (xyz each) as 12 floats st[a][m * 3 + xyz], padded. */
typedef float fd_state[4][16];

/* The state at v with step h from the control curves, rounded to float. */
static void curve_states(const double c[4][12], double v, double h, fd_state st)
{
    double f[12], d1[12], d2[12], d3[12];
    for (int l = 0; l < 12; l++) {
        double c1 = c[1][l], c2 = c[2][l], c3 = c[3][l];
        f[l] = ((c3 * v + c2) * v + c1) * v + c[0][l];
        /* Taylor terms f' h, f''/2 h^2, f'''/6 h^3 */
        double g1 = ((3 * c3 * v + 2 * c2) * v + c1) * h;
        double g2 = (3 * c3 * v + c2) * h * h;
        double g3 = c3 * h * h * h;
        d1[l] = g1 + g2 + g3;
        d2[l] = 2 * g2 + 6 * g3;
        d3[l] = 6 * g3;
    }
    for (int a = 0; a < 4; a++)
        for (int d = 0; d < 3; d++) {
            st[a][d] = (float)f[a * 3 + d];
            st[a][3 + d] = (float)d1[a * 3 + d];
            st[a][6 + d] = (float)d2[a * 3 + d];
            st[a][9 + d] = (float)d3[a * 3 + d];
        }
}

/* Rows `row[m]` (m < count) of the grid: column i is the Bernstein sum in u
 * of the four control curves' values st[a][m], plus `anchor` (xyz) in row
 * 0. For the state of a block (count 4) that is its first row and, in the
 * next three rows' storage, the row differences Δ, Δ², Δ³ of every column.
 * A first row given as offsets from its edge's anchor stays within rounding
 * of that edge; grid_exact_edges then writes the edge's own bits over it. */
static void state_rows(const fd_state st, const float anchor[4], const weight_table *wu, float *row0, size_t stride,
                       int count)
{
    uint32_t nu = wu->n;
#if defined(__SSE2__)
    if (count == 4) {
        /* x[a][m]: row m's xyz of control curve a, lane 3 cleared (it reads
         * the next row's x, or padding) */
        const __m128 xyz = _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1));
        __m128 x[4][4], an = _mm_loadu_ps(anchor);
        for (int a = 0; a < 4; a++)
            for (int m = 0; m < 4; m++)
                x[a][m] = _mm_and_ps(_mm_loadu_ps(st[a] + m * 3), xyz);
        for (uint32_t i = 0; i <= nu; i++) {
            _Alignas(16) float scratch[16];
            const float *w = splat_at(wu, i, scratch);
            __m128 s[4];
            for (int m = 0; m < 4; m++)
                s[m] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_load_ps(w), x[0][m]), _mm_mul_ps(_mm_load_ps(w + 12), x[3][m])),
                                  _mm_add_ps(_mm_mul_ps(_mm_load_ps(w + 4), x[1][m]), _mm_mul_ps(_mm_load_ps(w + 8), x[2][m])));
            s[0] = _mm_add_ps(an, s[0]);
            float *o = row0 + (size_t)i * 3;
            if (i < nu) {
                /* four floats where three belong: the next column overwrites the spill */
                for (int m = 0; m < 4; m++)
                    _mm_storeu_ps(o + (size_t)m * stride, s[m]);
            } else {
                for (int m = 0; m < 4; m++) {
                    _mm_storel_pi((__m64 *)(void *)(o + (size_t)m * stride), s[m]);
                    _mm_store_ss(o + (size_t)m * stride + 2, _mm_movehl_ps(s[m], s[m]));
                }
            }
        }
        return;
    }
#endif
    for (uint32_t i = 0; i <= nu; i++) {
        float scratch[4];
        const float *w = weights_at(wu, i, scratch);
        for (int m = 0; m < count; m++)
            for (int d = 0; d < 3; d++) {
                int l = m * 3 + d;
                float sum = (w[0] * st[0][l] + w[3] * st[3][l]) + (w[1] * st[1][l] + w[2] * st[2][l]);
                row0[(size_t)m * stride + (size_t)i * 3 + d] = m == 0 ? anchor[d] + sum : sum;
            }
    }
}

/* Steps a block of `rows` rows (>= 4) down the columns: rows 0..3 hold the
 * first row and the differences Δ, Δ², Δ³ (state_rows); each next row is
 * row + Δ, Δ += Δ², Δ² += Δ³, for every float of the row at once. Floats run
 * in independent lanes (each is one coordinate of one column), so any
 * grouping of them gives the same bits. The state of a group stays in
 * registers while it walks down the block: one store per four floats and
 * row. */
static void fd_block_rows(float *g, size_t stride, uint32_t rows)
{
    size_t j = 0;
#if defined(__SSE2__)
    /* the last, possibly overlapping vector reads its state before any is overwritten */
    size_t tail = stride & 3 ? stride - 4 : stride;
    __m128 tb = _mm_setzero_ps(), tp = tb, tq = tb, tr = tb;
    if (tail < stride) {
        tb = _mm_loadu_ps(g + tail);
        tp = _mm_loadu_ps(g + stride + tail);
        tq = _mm_loadu_ps(g + 2 * stride + tail);
        tr = _mm_loadu_ps(g + 3 * stride + tail);
    }
    for (; j + 12 <= stride; j += 12) {
        float *c = g + j;
        __m128 b0 = _mm_loadu_ps(c), b1 = _mm_loadu_ps(c + 4), b2 = _mm_loadu_ps(c + 8);
        __m128 p0 = _mm_loadu_ps(c + stride), p1 = _mm_loadu_ps(c + stride + 4), p2 = _mm_loadu_ps(c + stride + 8);
        __m128 q0 = _mm_loadu_ps(c + 2 * stride), q1 = _mm_loadu_ps(c + 2 * stride + 4),
               q2 = _mm_loadu_ps(c + 2 * stride + 8);
        __m128 r0 = _mm_loadu_ps(c + 3 * stride), r1 = _mm_loadu_ps(c + 3 * stride + 4),
               r2 = _mm_loadu_ps(c + 3 * stride + 8);
        __m128 f0 = _mm_setzero_ps(), f1 = f0, f2 = f0;
        for (uint32_t k = 1; k < rows; k++) {
            float *o = c + (size_t)k * stride;
            f0 = _mm_add_ps(f0, p0);
            f1 = _mm_add_ps(f1, p1);
            f2 = _mm_add_ps(f2, p2);
            p0 = _mm_add_ps(p0, q0);
            p1 = _mm_add_ps(p1, q1);
            p2 = _mm_add_ps(p2, q2);
            q0 = _mm_add_ps(q0, r0);
            q1 = _mm_add_ps(q1, r1);
            q2 = _mm_add_ps(q2, r2);
            _mm_storeu_ps(o, _mm_add_ps(b0, f0));
            _mm_storeu_ps(o + 4, _mm_add_ps(b1, f1));
            _mm_storeu_ps(o + 8, _mm_add_ps(b2, f2));
        }
    }
    for (; j + 4 <= stride; j += 4) {
        float *c = g + j;
        __m128 b = _mm_loadu_ps(c), p = _mm_loadu_ps(c + stride), q = _mm_loadu_ps(c + 2 * stride),
               r = _mm_loadu_ps(c + 3 * stride), f = _mm_setzero_ps();
        for (uint32_t k = 1; k < rows; k++) {
            f = _mm_add_ps(f, p);
            p = _mm_add_ps(p, q);
            q = _mm_add_ps(q, r);
            _mm_storeu_ps(c + (size_t)k * stride, _mm_add_ps(b, f));
        }
    }
    if (tail < stride) {
        __m128 f = _mm_setzero_ps();
        for (uint32_t k = 1; k < rows; k++) {
            f = _mm_add_ps(f, tp);
            tp = _mm_add_ps(tp, tq);
            tq = _mm_add_ps(tq, tr);
            _mm_storeu_ps(g + (size_t)k * stride + tail, _mm_add_ps(tb, f));
        }
    }
    j = stride;
#endif
    for (; j < stride; j++) {
        float b = g[j], p = g[stride + j], q = g[2 * stride + j], r = g[3 * stride + j], f = 0.0f;
        for (uint32_t k = 1; k < rows; k++) {
            f += p;
            p += q;
            q += r;
            g[(size_t)k * stride + j] = b + f;
        }
    }
}

/* The (nu+1) x (nv+1) grid of sum_a B_a(u) C_a(v) for four control curves
 * C_a, cubics in v with coefficients c[p][a * 3 + xyz]. Row k (v = k/nv)
 * is contiguous: out[(k * (nu+1) + i) * 3]. `first` (with `anchor`), when
 * given, replaces the state at v = 0; c is then needed only for later
 * blocks and short grids. The last row is left out when the caller fills
 * it (the patch's own v = 1 edge). */
static void fd_grid(const double c[4][12], const fd_state first, const float anchor[4], const weight_table *wu,
                    uint32_t nv, bool last_row, float *out)
{
    static const float no_anchor[4] = {0, 0, 0, 0};
    size_t stride = (size_t)(wu->n + 1) * 3;
    double h = 1.0 / nv;
    uint32_t per = fd_rows_per_block(nv), blocks = (nv + per - 1) / per, r0 = 0;
    fd_state st;
    for (uint32_t b = 0; b < blocks; b++) {
        uint32_t len = (nv - r0) / (blocks - b);
        float *g = out + (size_t)r0 * stride;
        for (uint32_t k = 0; k < len; k++) {
            const float *an = no_anchor;
            const float(*state)[16] = (const float(*)[16])st;
            if (r0 + k == 0 && first) {
                state = first;
                an = anchor;
            } else {
                curve_states(c, (double)(r0 + k) * h, h, st);
            }
            if (len >= 4) {
                state_rows(state, an, wu, g, stride, 4);
                fd_block_rows(g, stride, len);
                break;
            }
            state_rows(state, an, wu, g + (size_t)k * stride, stride, 1);
        }
        r0 += len;
    }
    if (last_row) {
        curve_states(c, 1.0, h, st);
        state_rows((const float(*)[16])st, no_anchor, wu, out + (size_t)nv * stride, stride, 1);
    }
}

/* A border curve ready for exact evaluation: the anchor A = (P0 + P3) / 2
 * and the control points' offsets O_a = P_a - A, in float, and from those
 * the sums O_0 + O_3, O_1 + O_2 and differences O_0 - O_3, O_1 - O_2. When
 * the curve is reversed, A, the offsets' order and the sums stay and the
 * differences change sign, exactly; a coordinate that is constant along the
 * curve (a collapsed edge, a planar border) has zero offsets, so it comes
 * out exactly. Zeros are +0 (they must weld): no offset, sum or difference
 * is -0, and so no point is. */
typedef struct border_curve {
    float anchor[4];
    float offset[4][4];
    float sum[2][4], diff[2][4];
    float end[2][4]; /* P0 and P3 themselves: corners are shared beyond the edge */
} border_curve;

/* The patch's control points in float, (x, y, z, 0) each, zeros made +0
 * (adding +0 does that and nothing else): p[a][b] = P_ab. */
static void patch_controls_f(const double *cp, float p[4][4][4])
{
    for (int k = 0; k < 16; k++) {
#if defined(__SSE2__)
        __m128 xy = _mm_cvtpd_ps(_mm_loadu_pd(cp + k * 3)), z = _mm_cvtpd_ps(_mm_load_sd(cp + k * 3 + 2));
        _mm_storeu_ps(p[k / 4][k % 4], _mm_add_ps(_mm_movelh_ps(xy, z), _mm_setzero_ps()));
#else
        for (int d = 0; d < 3; d++)
            p[k / 4][k % 4][d] = (float)cp[k * 3 + d] + 0.0f;
        p[k / 4][k % 4][3] = 0.0f;
#endif
    }
}

static void border_curves(const float p[4][4][4], border_curve e[4])
{
    /* edge 0 is v = 0 (P_a0), 1 is v = 1 (P_a3), 2 is u = 0 (P_0b), 3 is u = 1 (P_3b) */
    for (int c = 0; c < 4; c++) {
        const float *q[4];
        for (int k = 0; k < 4; k++)
            q[k] = c < 2 ? p[k][c ? 3 : 0] : p[c == 2 ? 0 : 3][k];
#if defined(__SSE2__)
        __m128 q0 = _mm_loadu_ps(q[0]), q3 = _mm_loadu_ps(q[3]);
        __m128 an = _mm_mul_ps(_mm_add_ps(q0, q3), _mm_set1_ps(0.5f));
        _mm_storeu_ps(e[c].end[0], q0);
        _mm_storeu_ps(e[c].end[1], q3);
        _mm_storeu_ps(e[c].anchor, an);
        __m128 o[4];
        for (int k = 0; k < 4; k++) {
            o[k] = _mm_sub_ps(_mm_loadu_ps(q[k]), an);
            _mm_storeu_ps(e[c].offset[k], o[k]);
        }
        _mm_storeu_ps(e[c].sum[0], _mm_add_ps(o[0], o[3]));
        _mm_storeu_ps(e[c].sum[1], _mm_add_ps(o[1], o[2]));
        _mm_storeu_ps(e[c].diff[0], _mm_sub_ps(o[0], o[3]));
        _mm_storeu_ps(e[c].diff[1], _mm_sub_ps(o[1], o[2]));
#else
        for (int d = 0; d < 4; d++) {
            e[c].end[0][d] = q[0][d];
            e[c].end[1][d] = q[3][d];
            e[c].anchor[d] = (q[0][d] + q[3][d]) * 0.5f;
            for (int k = 0; k < 4; k++)
                e[c].offset[k][d] = q[k][d] - e[c].anchor[d];
            e[c].sum[0][d] = e[c].offset[0][d] + e[c].offset[3][d];
            e[c].sum[1][d] = e[c].offset[1][d] + e[c].offset[2][d];
            e[c].diff[0][d] = e[c].offset[0][d] - e[c].offset[3][d];
            e[c].diff[1][d] = e[c].offset[1][d] - e[c].offset[2][d];
        }
#endif
    }
}

/* The block state at v = 0 in float from the control points: the control
 * curves' values as offsets from edge 0's anchor (edge 0's own offsets),
 * and their differences. */
static void first_state(const float p[4][4][4], const border_curve *edge0, uint32_t nv, fd_state st)
{
    float h = 1.0f / (float)nv;
#if defined(__SSE2__)
    __m128 h3 = _mm_set1_ps(3 * h), h3h = _mm_set1_ps(3 * h * h), hhh = _mm_set1_ps(h * h * h);
    __m128 two = _mm_set1_ps(2.0f), six = _mm_set1_ps(6.0f);
    for (int a = 0; a < 4; a++) {
        __m128 p0 = _mm_loadu_ps(p[a][0]), p1 = _mm_loadu_ps(p[a][1]), p2 = _mm_loadu_ps(p[a][2]),
               p3 = _mm_loadu_ps(p[a][3]);
        __m128 d0 = _mm_sub_ps(p1, p0), d1 = _mm_sub_ps(p2, p1), d2 = _mm_sub_ps(p3, p2);
        __m128 e1 = _mm_sub_ps(d1, d0), e2 = _mm_sub_ps(d2, d1);
        __m128 g1 = _mm_mul_ps(d0, h3), g2 = _mm_mul_ps(e1, h3h), g3 = _mm_mul_ps(_mm_sub_ps(e2, e1), hhh);
        __m128 g36 = _mm_mul_ps(six, g3);
        /* four-float stores three floats apart, in order: each overwrites the last one's spill */
        _mm_storeu_ps(st[a], _mm_loadu_ps(edge0->offset[a]));
        _mm_storeu_ps(st[a] + 3, _mm_add_ps(_mm_add_ps(g1, g2), g3));
        _mm_storeu_ps(st[a] + 6, _mm_add_ps(_mm_mul_ps(two, g2), g36));
        _mm_storeu_ps(st[a] + 9, g36);
    }
#else
    float h3 = 3 * h, h3h = 3 * h * h, hhh = h * h * h;
    for (int a = 0; a < 4; a++)
        for (int d = 0; d < 3; d++) {
            float p0 = p[a][0][d], p1 = p[a][1][d], p2 = p[a][2][d], p3 = p[a][3][d];
            float e1 = (p2 - p1) - (p1 - p0), e2 = (p3 - p2) - (p2 - p1);
            float g1 = (p1 - p0) * h3, g2 = e1 * h3h, g3 = (e2 - e1) * hhh;
            st[a][d] = edge0->offset[a][d];
            st[a][3 + d] = (g1 + g2) + g3;
            st[a][6 + d] = 2 * g2 + 6 * g3;
            st[a][9 + d] = 6 * g3;
        }
#endif
}

/* Point t/n of a border curve: the anchor plus the Bernstein sum of the
 * offsets, split into the part even under reversal (sums times sums of
 * weights) and the odd part (differences times differences):
 * w0 O0 + w3 O3 = ((w0 + w3)(O0 + O3) + (w0 - w3)(O0 - O3)) / 2, likewise
 * for 1 and 2. Reversed control points with reversed weights flip the sign
 * of both factors of each odd product, so an edge shared by two patches
 * comes out bit-identical whichever way each runs along it, and the points
 * at t and n - t share both parts (border_pair). */
#if !defined(__SSE2__)
static void border_point(const border_curve *e, const float w[4], float *o)
{
    float b[4];
    border_weights(w, b);
    for (int d = 0; d < 3; d++) {
        float even = b[0] * e->sum[0][d] + b[1] * e->sum[1][d];
        float odd = b[2] * e->diff[0][d] + b[3] * e->diff[1][d];
        o[d] = e->anchor[d] + (even + odd);
    }
}
#endif

#if defined(__SSE2__)
/* A border curve's anchor, sums and differences in registers, and its
 * point at the splatted border weights b, as border_point computes it. */
typedef struct border_regs {
    __m128 an, s0, s1, d0, d1;
} border_regs;

static border_regs border_load(const border_curve *e)
{
    border_regs r = {_mm_loadu_ps(e->anchor), _mm_loadu_ps(e->sum[0]), _mm_loadu_ps(e->sum[1]),
                     _mm_loadu_ps(e->diff[0]), _mm_loadu_ps(e->diff[1])};
    return r;
}

static __m128 border_even(const border_regs *r, const float *b)
{
    return _mm_add_ps(_mm_mul_ps(_mm_load_ps(b), r->s0), _mm_mul_ps(_mm_load_ps(b + 4), r->s1));
}

static __m128 border_odd(const border_regs *r, const float *b)
{
    return _mm_add_ps(_mm_mul_ps(_mm_load_ps(b + 8), r->d0), _mm_mul_ps(_mm_load_ps(b + 12), r->d1));
}

static __m128 border_at(const border_regs *r, const float *b)
{
    return _mm_add_ps(r->an, _mm_add_ps(border_even(r, b), border_odd(r, b)));
}

/* Points t and n - t at once from the border weights at t: the even part
 * is shared, the odd part's sign flips, and x - y is x + (-y) exactly, so
 * both are border_at's bits. */
static void border_pair(const border_regs *r, const float *b, __m128 *at_t, __m128 *at_n_t)
{
    __m128 even = border_even(r, b), odd = border_odd(r, b);
    *at_t = _mm_add_ps(r->an, _mm_add_ps(even, odd));
    *at_n_t = _mm_add_ps(r->an, _mm_sub_ps(even, odd));
}

static void store3(float *o, __m128 v)
{
    _mm_storel_pi((__m64 *)(void *)o, v);
    _mm_store_ss(o + 2, _mm_movehl_ps(v, v));
}

/* The small kernel's pieces are inlined into it with n a constant (see
 * grid_small), so that their loops unroll and the table look-ups fold. */
#if defined(__GNUC__)
#define FD_INLINE __attribute__((always_inline)) inline
#else
#define FD_INLINE inline
#endif

/* The border weights at t of a table of n steps: n < FD_WEIGHT_TABLE is
 * the table's own test for being filled, spelled so that it folds where n
 * is a constant. */
static FD_INLINE const float *border_weights_at(const weight_table *w, uint32_t n, uint32_t t, float *scratch)
{
    return n < FD_WEIGHT_TABLE ? w->border[t] : border_splat_at(w, t, scratch);
}

/* The interior points of the row edges v = 0 (e0, into row0) and v = 1
 * (e1, into row1), points t and n - t as a pair (border_pair). The left
 * one's four-float store spills onto a point written after it (the next
 * pair's, the middle one, or its own partner), the right one's and the
 * middle one's could not, so they store three. */
static void border_rows(const border_regs *e0, const border_regs *e1, const weight_table *wu, uint32_t n, float *row0,
                        float *row1)
{
    uint32_t t = 1;
    for (; 2 * t < n; t++) {
        _Alignas(16) float scratch[16];
        const float *b = border_weights_at(wu, n, t, scratch);
        __m128 l0, r0, l1, r1;
        border_pair(e0, b, &l0, &r0);
        border_pair(e1, b, &l1, &r1);
        _mm_storeu_ps(row0 + (size_t)t * 3, l0);
        store3(row0 + (size_t)(n - t) * 3, r0);
        _mm_storeu_ps(row1 + (size_t)t * 3, l1);
        store3(row1 + (size_t)(n - t) * 3, r1);
    }
    if (2 * t == n) {
        _Alignas(16) float scratch[16];
        const float *b = border_weights_at(wu, n, t, scratch);
        store3(row0 + (size_t)t * 3, border_at(e0, b));
        store3(row1 + (size_t)t * 3, border_at(e1, b));
    }
}

/* The interior points of the column edges u = 0 (e2) and u = 1 (e3) of a
 * grid of nu + 1 columns at pos, paired likewise. u = 0 stores three
 * floats (a spill would land on the interior), and so does u = 1 but for
 * the lower point of each pair, whose spill lands on the next row's u = 0
 * point, written after it (the last on a corner, written last). */
static void border_columns(const border_regs *e2, const border_regs *e3, const weight_table *wv, uint32_t n,
                           uint32_t nu, float *pos)
{
    uint32_t t = 1;
    size_t stride = ((size_t)nu + 1) * 3;
    for (; 2 * t < n; t++) {
        _Alignas(16) float scratch[16];
        const float *b = border_weights_at(wv, n, t, scratch);
        __m128 l2, r2, l3, r3;
        border_pair(e2, b, &l2, &r2);
        border_pair(e3, b, &l3, &r3);
        float *o = pos + (size_t)t * stride, *q = pos + (size_t)(n - t) * stride;
        _mm_storeu_ps(o + (size_t)nu * 3, l3);
        store3(o, l2);
        store3(q, r2);
        store3(q + (size_t)nu * 3, r3);
    }
    if (2 * t == n) {
        _Alignas(16) float scratch[16];
        const float *b = border_weights_at(wv, n, t, scratch);
        float *o = pos + (size_t)t * stride;
        store3(o, border_at(e2, b));
        store3(o + (size_t)nu * 3, border_at(e3, b));
    }
}
#endif

/* Overwrites the grid's border with each edge curve evaluated from its own
 * control points, so that neighbouring patches produce the same bits there. */
static void grid_exact_edges(const border_curve e[4], const weight_table *wu, const weight_table *wv, float *pos)
{
    uint32_t nu = wu->n, nv = wv->n;
    size_t cols = (size_t)nu + 1;
#if defined(__SSE2__)
    {
        border_regs r[4];
        for (int c = 0; c < 4; c++)
            r[c] = border_load(&e[c]);
        border_columns(&r[2], &r[3], wv, nv, nu, pos);
        border_rows(&r[0], &r[1], wu, nu, pos, pos + (size_t)nv * cols * 3);
    }
#else
    for (uint32_t k = 1; k < nv; k++) {
        float scratch[4], *o = pos + (size_t)k * cols * 3;
        const float *w = weights_at(wv, k, scratch);
        border_point(&e[2], w, o);
        border_point(&e[3], w, o + (size_t)nu * 3);
    }
    for (uint32_t i = 1; i < nu; i++) {
        float scratch[4];
        const float *w = weights_at(wu, i, scratch);
        border_point(&e[0], w, pos + (size_t)i * 3);
        border_point(&e[1], w, pos + ((size_t)nv * cols + i) * 3);
    }
#endif
    for (int r = 0; r < 2; r++) {
        float *o = pos + (r ? (size_t)nv * cols * 3 : 0);
        memcpy(o, e[2].end[r], 3 * sizeof(float));
        memcpy(o + (size_t)nu * 3, e[3].end[r], 3 * sizeof(float));
    }
}

#if defined(__SSE2__) && defined(__GNUC__)
#define FD_HAVE_AVX_KERNEL 1
/* Grids of at most this many steps each way take grid_small: at such sizes
 * the per-patch setup of the row-wise path (control curves in double, the
 * block state, its Bernstein sums per column) costs as much as the
 * differencing itself. Sixteen float steps in u and sixteen in v keep the
 * accumulated rounding under a dozen ulps of the patch's coordinates, well
 * inside the 2e-6 x extent bound. */
#define FD_SMALL 16

/* The small kernel runs with AVX where the processor has it (checked once
 * per grid call): two points per register, one in each 128-bit lane, halve
 * its arithmetic. Each lane does the same operations in the same order on
 * every processor (no fused multiply-add: the build contracts nothing), so
 * the bits are the same everywhere AVX is; without it the row-wise path
 * runs, with the same border bits (shared edges still match) and interior
 * points that may differ in their last bits. */
#define FD_AVX __attribute__((target("avx"), always_inline)) inline

/* Two points (x, y, z, 0), lo in the low lane. */
static FD_AVX __m256 lane_pair(const float *lo, const float *hi)
{
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_load_ps(lo)), _mm_load_ps(hi), 1);
}

static FD_AVX __m128 high_lane(__m256 v)
{
    return _mm256_extractf128_ps(v, 1);
}

/* The forward differences (§8.14) at t = 0 of the cubic Bézier with control
 * points q0..q3 and step h (h3 = 3h, h3h = 3h^2, hhh = h^3): d[0] the value,
 * d[1..3] Δ, Δ², Δ³, as first_state computes them. The power-form
 * coefficients are 3(q1 - q0), 3(q2 - 2q1 + q0) and q3 - 3q2 + 3q1 - q0, as
 * differences of differences. */
static FD_AVX void bezier_differences(__m256 q0, __m256 q1, __m256 q2, __m256 q3, float h, __m256 d[4])
{
    __m256 h3 = _mm256_set1_ps(3 * h), h3h = _mm256_set1_ps(3 * h * h), hhh = _mm256_set1_ps(h * h * h);
    __m256 d0 = _mm256_sub_ps(q1, q0), d1 = _mm256_sub_ps(q2, q1), d2 = _mm256_sub_ps(q3, q2);
    __m256 e1 = _mm256_sub_ps(d1, d0), e2 = _mm256_sub_ps(d2, d1);
    __m256 g1 = _mm256_mul_ps(d0, h3), g2 = _mm256_mul_ps(e1, h3h), g3 = _mm256_mul_ps(_mm256_sub_ps(e2, e1), hhh);
    __m256 g36 = _mm256_mul_ps(_mm256_set1_ps(6.0f), g3);
    d[0] = q0;
    d[1] = _mm256_add_ps(_mm256_add_ps(g1, g2), g3);
    d[2] = _mm256_add_ps(_mm256_add_ps(g2, g2), g36);
    d[3] = g36;
}

/* Two border curves side by side, as border_curves forms one. */
typedef struct border_pair_regs {
    __m256 an, s0, s1, d0, d1;
} border_pair_regs;

static FD_AVX border_pair_regs border_pair_from(__m256 q0, __m256 q1, __m256 q2, __m256 q3)
{
    __m256 an = _mm256_mul_ps(_mm256_add_ps(q0, q3), _mm256_set1_ps(0.5f));
    __m256 o0 = _mm256_sub_ps(q0, an), o1 = _mm256_sub_ps(q1, an), o2 = _mm256_sub_ps(q2, an),
           o3 = _mm256_sub_ps(q3, an);
    border_pair_regs r = {an, _mm256_add_ps(o0, o3), _mm256_add_ps(o1, o2), _mm256_sub_ps(o0, o3),
                          _mm256_sub_ps(o1, o2)};
    return r;
}

/* Both curves' interior points t = 1..n-1 into out[t], as border_pair
 * computes them: t and n - t from the weights at t. */
static FD_AVX void border_pair_points(const border_pair_regs *r, const weight_table *w, uint32_t n, __m256 *out)
{
    for (uint32_t t = 1; 2 * t <= n; t++) {
        _Alignas(16) float scratch[16];
        const float *b = border_weights_at(w, n, t, scratch);
        __m256 even = _mm256_add_ps(_mm256_mul_ps(_mm256_broadcast_ss(b), r->s0),
                                    _mm256_mul_ps(_mm256_broadcast_ss(b + 4), r->s1));
        __m256 odd = _mm256_add_ps(_mm256_mul_ps(_mm256_broadcast_ss(b + 8), r->d0),
                                   _mm256_mul_ps(_mm256_broadcast_ss(b + 12), r->d1));
        out[t] = _mm256_add_ps(r->an, _mm256_add_ps(even, odd));
        if (2 * t < n)
            out[n - t] = _mm256_add_ps(r->an, _mm256_sub_ps(even, odd));
    }
}

/* Steps the table one column along u: x[p] = D[1..2][p] side by side,
 * y[p] = D[3][p] in the low lane. */
static FD_AVX void table_step(__m256 x[4], __m256 y[4])
{
    for (int p = 0; p < 3; p++) {
        x[p] = _mm256_add_ps(x[p], x[p + 1]);
        y[p] = _mm256_add_ps(y[p], y[p + 1]);
    }
}

/* One patch's grid in a single pass, all state in registers: forward
 * differencing in two directions. Each control curve Q_a(v) (a along u)
 * gets its differences Δv^m at v = 0; for each m the four of them are the
 * control points of a cubic in u, whose differences Δu^p give the table
 * D[m][p] = Δu^p Δv^m P(0, 0). Stepping the table along u gives, column by
 * column, the v-differences of that column; with its value on the v = 0
 * edge, the book's loop (f += Δ; Δ += Δ²; Δ² += Δ³) then steps it down the
 * rows, two columns at a time. Only the interior is kept: the border is
 * each edge curve evaluated exactly from its own control points, as
 * grid_exact_edges evaluates it, so that neighbours share its bits.
 *
 * Stores write four floats where three belong, in an order where the spill
 * lands on a point written after it; where none is, three. */
static FD_AVX void grid_small_n(const weight_table *wu, const weight_table *wv, uint32_t nu, uint32_t nv,
                                const double *cp, float *pos)
{
    size_t stride = ((size_t)nu + 1) * 3;
    float *last = pos + (size_t)nv * stride;
    _Alignas(16) float p[4][4][4];
    {
        /* patch_controls_f four doubles at a time; the last point's read
         * would run past the patch */
        __m128 zero = _mm_setzero_ps();
        for (int k = 0; k < 15; k++) {
            __m128 v = _mm256_cvtpd_ps(_mm256_loadu_pd(cp + k * 3));
            _mm_store_ps(p[k / 4][k % 4], _mm_add_ps(_mm_blend_ps(v, zero, 8), zero));
        }
        __m128 xy = _mm_cvtpd_ps(_mm_loadu_pd(cp + 45)), z = _mm_cvtpd_ps(_mm_load_sd(cp + 47));
        _mm_store_ps(p[3][3], _mm_add_ps(_mm_movelh_ps(xy, z), zero));
    }
#define PAIR(a0, b0, a1, b1) lane_pair(p[a0][b0], p[a1][b1])

    /* edges v = 0 (P_a0) and v = 1 (P_a3), rows 0 and nv, in address
     * order: the last point's spill lands on a corner, written last */
    __m256 rows[FD_SMALL + 1];
    {
        border_pair_regs e = border_pair_from(PAIR(0, 0, 0, 3), PAIR(1, 0, 1, 3), PAIR(2, 0, 2, 3), PAIR(3, 0, 3, 3));
        border_pair_points(&e, wu, nu, rows);
        for (uint32_t t = 1; t < nu; t++) {
            _mm_storeu_ps(pos + (size_t)t * 3, _mm256_castps256_ps128(rows[t]));
            _mm_storeu_ps(last + (size_t)t * 3, high_lane(rows[t]));
        }
    }

    /* s01[m] = Δv^m of control curves 0 and 1, s23[m] of 2 and 3; then the
     * table's x (m = 1, 2) and y (m = 3) from them along u */
    float hu = 1.0f / (float)nu, hv = 1.0f / (float)nv;
    __m256 s01[4], s23[4], x[4], y[4];
    bezier_differences(PAIR(0, 0, 1, 0), PAIR(0, 1, 1, 1), PAIR(0, 2, 1, 2), PAIR(0, 3, 1, 3), hv, s01);
    bezier_differences(PAIR(2, 0, 3, 0), PAIR(2, 1, 3, 1), PAIR(2, 2, 3, 2), PAIR(2, 3, 3, 3), hv, s23);
    bezier_differences(_mm256_permute2f128_ps(s01[1], s01[2], 0x20), _mm256_permute2f128_ps(s01[1], s01[2], 0x31),
                       _mm256_permute2f128_ps(s23[1], s23[2], 0x20), _mm256_permute2f128_ps(s23[1], s23[2], 0x31), hu,
                       x);
    bezier_differences(s01[3], _mm256_permute2f128_ps(s01[3], s01[3], 0x01), s23[3],
                       _mm256_permute2f128_ps(s23[3], s23[3], 0x01), hu, y);
#undef PAIR

    /* the interior, columns i and i + 1 together (the last alone, in both
     * lanes, where their count is odd): each store's spill lands on the
     * next column, or on u = 1, written after */
    for (uint32_t i = 1; i < nu; i += 2) {
        bool pair = i + 1 < nu;
        table_step(x, y);
        __m256 x0 = x[0], y0 = y[0];
        if (pair)
            table_step(x, y);
        __m256 f = _mm256_permute2f128_ps(rows[i], rows[pair ? i + 1 : i], 0x20);
        __m256 d1 = _mm256_permute2f128_ps(x0, x[0], 0x20), d2 = _mm256_permute2f128_ps(x0, x[0], 0x31),
               d3 = _mm256_permute2f128_ps(y0, y[0], 0x20);
        float *o = pos + (size_t)i * 3;
        for (uint32_t k = 1; k < nv; k++) {
            o += stride;
            f = _mm256_add_ps(f, d1);
            d1 = _mm256_add_ps(d1, d2);
            d2 = _mm256_add_ps(d2, d3);
            _mm_storeu_ps(o, _mm256_castps256_ps128(f));
            if (pair)
                _mm_storeu_ps(o + 3, high_lane(f));
        }
    }

    /* edges u = 0 (P_0b) and u = 1 (P_3b), row by row: u = 0 stores three
     * (its spill would land on the interior), u = 1 four, its spill
     * landing on the next row's u = 0 point or, last, on a corner */
    {
        border_pair_regs e = border_pair_from(lane_pair(p[0][0], p[3][0]), lane_pair(p[0][1], p[3][1]),
                                              lane_pair(p[0][2], p[3][2]), lane_pair(p[0][3], p[3][3]));
        __m256 cols[FD_SMALL + 1];
        border_pair_points(&e, wv, nv, cols);
        for (uint32_t t = 1; t < nv; t++) {
            float *o = pos + (size_t)t * stride;
            store3(o, _mm256_castps256_ps128(cols[t]));
            _mm_storeu_ps(o + (size_t)nu * 3, high_lane(cols[t]));
        }
    }
    /* the corners are the control points themselves */
    store3(pos, _mm_load_ps(p[0][0]));
    store3(pos + (size_t)nu * 3, _mm_load_ps(p[3][0]));
    store3(last, _mm_load_ps(p[0][3]));
    store3(last + (size_t)nu * 3, _mm_load_ps(p[3][3]));
}

/* N = 8, the common small level, gets its own copy of the kernel with the
 * sizes constant: every loop unrolls and every offset is fixed. The same
 * operations in the same order, so the same bits as the general copy. */
__attribute__((target("avx"))) static void grid_small(const weight_table *wu, const weight_table *wv, const double *cp,
                                                      float *pos)
{
    if (wu->n == 8 && wv->n == 8)
        grid_small_n(wu, wv, 8, 8, cp, pos);
    else
        grid_small_n(wu, wv, wu->n, wv->n, cp, pos);
}
#endif

/* The partial derivatives' grids (for normals) through the row-wise kernel:
 * d/du is the hodograph of the control polygon in u, raised back to degree
 * 3; d/dv differentiates each control curve. */
static void grid_derivatives(const weight_table *wu, uint32_t nv, const double *cp, float *du, float *dv)
{
    double c[4][12], cu[4][12], cv[4][12];
    patch_control_curves(cp, c);
    for (int q = 0; q < 4; q++)
        for (int d = 0; d < 3; d++) {
            double h0 = 3 * (c[q][3 + d] - c[q][d]), h1 = 3 * (c[q][6 + d] - c[q][3 + d]),
                   h2 = 3 * (c[q][9 + d] - c[q][6 + d]);
            cu[q][d] = h0;
            cu[q][3 + d] = (h0 + 2 * h1) / 3;
            cu[q][6 + d] = (2 * h1 + h2) / 3;
            cu[q][9 + d] = h2;
        }
    for (int l = 0; l < 12; l++) {
        cv[0][l] = c[1][l];
        cv[1][l] = 2 * c[2][l];
        cv[2][l] = 3 * c[3][l];
        cv[3][l] = 0;
    }
    fd_grid((const double(*)[12])cu, NULL, NULL, wu, nv, true, du);
    fd_grid((const double(*)[12])cv, NULL, NULL, wu, nv, true, dv);
}

/* Grid of (nu+1) x (nv+1) points of one patch, row k (v = k/nv) contiguous:
 * pos[(k * (nu+1) + i) * 3]. Small grids take grid_small; otherwise fd_grid
 * forward-differences all columns down the rows at once, from row 0
 * evaluated as the v = 0 edge, and the rest of the border is then evaluated
 * exactly. du and dv (both or neither) receive the partial derivatives. */
void geo_patch_grid_fd(const fd_plan *plan, const double *cp, float *pos, float *du, float *dv)
{
    const weight_table *wu = &plan->wu, *wv = plan->wv;
    uint32_t nv = wv->n;
#if defined(FD_HAVE_AVX_KERNEL)
    if (plan->avx && wu->n <= FD_SMALL && nv <= FD_SMALL) {
        grid_small(wu, wv, cp, pos);
        if (du)
            grid_derivatives(wu, nv, cp, du, dv);
        return;
    }
#endif
    float p[4][4][4];
    border_curve e[4];
    fd_state first;
    patch_controls_f(cp, p);
    border_curves((const float(*)[4][4])p, e);
    first_state((const float(*)[4][4])p, &e[0], nv, first);
    double c[4][12];
    if (nv < 4 || nv > fd_rows_per_block(nv))
        patch_control_curves(cp, c);
    fd_grid((const double(*)[12])c, (const float(*)[16])first, e[0].anchor, wu, nv, false, pos);
    grid_exact_edges(e, wu, wv, pos);
    if (du)
        grid_derivatives(wu, nv, cp, du, dv);
}

/* grid_exact_edges with its own weight tables, for the direct methods. */
void geo_patch_grid_edges(const double *cp, uint32_t nu, uint32_t nv, float *pos)
{
    weight_table wu, wv;
    weight_table_init(&wu, nu);
    weight_table_init(&wv, nv);
    float p[4][4][4];
    border_curve e[4];
    patch_controls_f(cp, p);
    border_curves((const float(*)[4][4])p, e);
    grid_exact_edges(e, &wu, &wv, pos);
}

geo_status geo_patch_grids(const geo_patch_set *set, uint32_t first, uint32_t count, uint32_t nu, uint32_t nv,
                           geo_eval_method method, float *positions)
{
    if (first > set->patch_count || count > set->patch_count - first || nu == 0 || nv == 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "patch grid: patches %u..+%u of %u, %u x %u steps", first, count,
                        set->patch_count, nu, nv);
    size_t per = (size_t)(nu + 1) * (nv + 1) * 3;
    if (method == GEO_EVAL_FORWARD_DIFFERENCE) {
        fd_plan plan;
        geo_fd_plan_init(&plan, nu, nv);
        for (uint32_t p = 0; p < count; p++)
            geo_patch_grid_fd(&plan, set->control + (size_t)(first + p) * 48, positions + per * p, NULL, NULL);
    } else {
        for (uint32_t p = 0; p < count; p++) {
            const double *cp = set->control + (size_t)(first + p) * 48;
            geo_patch_grid_direct(cp, nu, nv, method, positions + per * p);
            geo_patch_grid_edges(cp, nu, nv, positions + per * p);
        }
    }
    return GEO_OK;
}

geo_status geo_patch_grid(const geo_patch_set *set, uint32_t patch, uint32_t nu, uint32_t nv, geo_eval_method method,
                          float *positions)
{
    if (patch >= set->patch_count)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "patch grid: patch %u of %u, %u x %u steps", patch,
                        set->patch_count, nu, nv);
    return geo_patch_grids(set, patch, 1, nu, nv, method, positions);
}
