/* Curved PN triangles (§8.13; Vlachos, Peters, Boyd, Mitchell 2001): a
 * cubic triangle patch and a quadratic normal field over each flat triangle
 * from its corner positions and normals, tessellated by forward
 * differencing with the shared edges evaluated in a canonical orientation,
 * so neighbouring triangles meet without cracks. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <string.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "geo/curve.h"
#include "geo/pn.h"
#include "geo/vecmath.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/memory_limit.h"
#include "internal/mesh_build.h"

#define DEFAULT_MAX_VERTICES (1ull << 28) /* geo_pn_options.max_vertices = 0 */

geo_pn_options geo_pn_options_default(void)
{
    geo_pn_options o;
    memset(&o, 0, sizeof o);
    o.level = 4;
    return o;
}

enum { B300, B030, B003, B210, B120, B021, B012, B102, B201, B111 };
enum { N200, N020, N002, N110, N011, N101 };

/* Edge control point near corner a on edge a-b: the point a third of the way
 * along, projected onto a's tangent plane (Vlachos et al.: w_ij = (Pj - Pi) . Ni). */
static void pn_edge_point(const double a[3], const double na[3], const double b[3], double out[3])
{
    double w = (b[0] - a[0]) * na[0] + (b[1] - a[1]) * na[1] + (b[2] - a[2]) * na[2];
    for (int d = 0; d < 3; d++)
        out[d] = (2.0 * a[d] + b[d] - w * na[d]) / 3.0;
}

/* Mid-edge normal coefficient: the average of the end normals reflected in
 * the plane perpendicular to the edge, v_ij = 2 (Pj - Pi).(Ni + Nj) / |Pj - Pi|^2. */
static void pn_edge_normal(const double a[3], const double na[3], const double b[3], const double nb[3],
                           double out[3])
{
    double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double len2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    double v = len2 > 0 ? 2.0 * (e[0] * (na[0] + nb[0]) + e[1] * (na[1] + nb[1]) + e[2] * (na[2] + nb[2])) / len2 : 0.0;
    double n[3], l = 0;
    for (int d = 0; d < 3; d++) {
        n[d] = na[d] + nb[d] - v * e[d];
        l += n[d] * n[d];
    }
    l = l > 0 ? 1.0 / sqrt(l) : 0.0;
    for (int d = 0; d < 3; d++)
        out[d] = n[d] * l;
}

void geo_pn_control_points(const float p[9], const float n[9], geo_pn_triangle *t)
{
    double P[3][3], N[3][3];
    double (*b)[3] = t->b, (*nq)[3] = t->n;
    for (int k = 0; k < 3; k++)
        for (int d = 0; d < 3; d++) {
            P[k][d] = p[k * 3 + d];
            N[k][d] = n[k * 3 + d];
        }
    for (int k = 0; k < 3; k++)
        geo_d3_normalize(N[k]);
    for (int d = 0; d < 3; d++) {
        b[B300][d] = P[0][d];
        b[B030][d] = P[1][d];
        b[B003][d] = P[2][d];
    }
    pn_edge_point(P[0], N[0], P[1], b[B210]);
    pn_edge_point(P[1], N[1], P[0], b[B120]);
    pn_edge_point(P[1], N[1], P[2], b[B021]);
    pn_edge_point(P[2], N[2], P[1], b[B012]);
    pn_edge_point(P[2], N[2], P[0], b[B102]);
    pn_edge_point(P[0], N[0], P[2], b[B201]);
    /* b111 = E + (E - V) / 2 (the paper); the book's ((V + E) / 2) is a
     * different, flatter centre that loses quadratic precision. */
    for (int d = 0; d < 3; d++) {
        double E = (b[B210][d] + b[B120][d] + b[B021][d] + b[B012][d] + b[B102][d] + b[B201][d]) / 6.0;
        double V = (P[0][d] + P[1][d] + P[2][d]) / 3.0;
        b[B111][d] = E + (E - V) / 2.0;
    }
    for (int d = 0; d < 3; d++) {
        nq[N200][d] = N[0][d];
        nq[N020][d] = N[1][d];
        nq[N002][d] = N[2][d];
    }
    pn_edge_normal(P[0], N[0], P[1], N[1], nq[N110]);
    pn_edge_normal(P[1], N[1], P[2], N[2], nq[N011]);
    pn_edge_normal(P[2], N[2], P[0], N[0], nq[N101]);
}

void geo_pn_evaluate(const geo_pn_triangle *t, double u, double v, double position[3], double normal[3])
{
    const double (*b)[3] = t->b, (*nq)[3] = t->n;
    double w = 1.0 - u - v;
    /* b(u,v) = sum over i+j+k=3 of b_ijk 3!/(i!j!k!) w^i u^j v^k; the book's
     * printed sum has b210 twice: the w^2 v term belongs to b201. */
    for (int d = 0; d < 3; d++) {
        position[d] = b[B300][d] * w * w * w + b[B030][d] * u * u * u + b[B003][d] * v * v * v +
                      b[B210][d] * 3 * w * w * u + b[B120][d] * 3 * w * u * u + b[B201][d] * 3 * w * w * v +
                      b[B021][d] * 3 * u * u * v + b[B102][d] * 3 * w * v * v + b[B012][d] * 3 * u * v * v +
                      b[B111][d] * 6 * w * u * v;
        if (normal)
            normal[d] = nq[N200][d] * w * w + nq[N020][d] * u * u + nq[N002][d] * v * v + nq[N110][d] * w * u +
                        nq[N011][d] * u * v + nq[N101][d] * w * v;
    }
    if (normal)
        geo_d3_normalize(normal);
}

/* A PN triangle's rows v = const as polynomials in u (w = s - u,
 * s = 1 - v): collecting the paper's sum by powers of u, the coefficient of
 * u^k is a Bézier polynomial in v of degree 3 - k whose control points are
 * differences of the control net; c[k][i] is its i-th control point. The
 * normal field's rows likewise, one degree lower. */
typedef struct pn_rows {
    double c[4][4][3];
    int degree;
} pn_rows;

static void pn_rows_cubic(const geo_pn_triangle *tri, pn_rows *r)
{
    const double(*b)[3] = tri->b;
    r->degree = 3;
    for (int d = 0; d < 3; d++) {
        r->c[0][0][d] = b[B300][d];
        r->c[0][1][d] = b[B201][d];
        r->c[0][2][d] = b[B102][d];
        r->c[0][3][d] = b[B003][d];
        r->c[1][0][d] = 3 * (b[B210][d] - b[B300][d]);
        r->c[1][1][d] = 3 * (b[B111][d] - b[B201][d]);
        r->c[1][2][d] = 3 * (b[B012][d] - b[B102][d]);
        r->c[2][0][d] = 3 * (b[B300][d] - 2 * b[B210][d] + b[B120][d]);
        r->c[2][1][d] = 3 * (b[B201][d] - 2 * b[B111][d] + b[B021][d]);
        r->c[3][0][d] = b[B030][d] - b[B300][d] + 3 * (b[B210][d] - b[B120][d]);
    }
}

static void pn_rows_normal(const geo_pn_triangle *tri, bool linear, pn_rows *r)
{
    const double(*nq)[3] = tri->n;
    memset(r, 0, sizeof *r);
    r->degree = 2;
    for (int d = 0; d < 3; d++) {
        if (linear) {
            /* w N1 + u N2 + v N3 */
            r->c[0][0][d] = nq[N200][d];
            r->c[0][1][d] = 0.5 * (nq[N200][d] + nq[N002][d]);
            r->c[0][2][d] = nq[N002][d];
            r->c[1][0][d] = r->c[1][1][d] = nq[N020][d] - nq[N200][d];
            continue;
        }
        r->c[0][0][d] = nq[N200][d];
        r->c[0][1][d] = 0.5 * nq[N101][d];
        r->c[0][2][d] = nq[N002][d];
        r->c[1][0][d] = nq[N110][d] - 2 * nq[N200][d];
        r->c[1][1][d] = nq[N011][d] - nq[N101][d];
        r->c[2][0][d] = nq[N200][d] + nq[N020][d] - nq[N110][d];
    }
}

/* Scales `count` xyz vectors to unit length (zero stays zero). Four at a
 * time: the interleaved x0y0z0x1 y1z1x2y2 z2x3y3z3 is transposed by
 * shuffles to x, y, z vectors, so the lengths, square roots and divisions
 * are one vector operation each, then the factors are spread back. */
static void normalize_xyz(float *v, size_t count)
{
    size_t i = 0;
#if defined(__SSE2__)
    for (; i + 4 <= count; i += 4) {
        float *q = v + i * 3;
        __m128 v0 = _mm_loadu_ps(q), v1 = _mm_loadu_ps(q + 4), v2 = _mm_loadu_ps(q + 8);
        __m128 b = _mm_shuffle_ps(v1, v2, _MM_SHUFFLE(0, 1, 0, 2));                 /* x2 . x3 . */
        __m128 x = _mm_shuffle_ps(v0, b, _MM_SHUFFLE(2, 0, 3, 0));                  /* x0 x1 x2 x3 */
        __m128 ya = _mm_shuffle_ps(v0, v1, _MM_SHUFFLE(0, 0, 0, 1));                /* y0 . y1 . */
        __m128 yb = _mm_shuffle_ps(v1, v2, _MM_SHUFFLE(0, 2, 0, 3));                /* y2 . y3 . */
        __m128 y = _mm_shuffle_ps(ya, yb, _MM_SHUFFLE(2, 0, 2, 0));                 /* y0 y1 y2 y3 */
        __m128 za = _mm_shuffle_ps(v0, v1, _MM_SHUFFLE(0, 1, 0, 2));                /* z0 . z1 . */
        __m128 z = _mm_shuffle_ps(za, v2, _MM_SHUFFLE(3, 0, 2, 0));                 /* z0 z1 z2 z3 */
        __m128 len2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y)), _mm_mul_ps(z, z));
        __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), _mm_sqrt_ps(len2));
        inv = _mm_and_ps(inv, _mm_cmpgt_ps(len2, _mm_setzero_ps()));
        _mm_storeu_ps(q, _mm_mul_ps(v0, _mm_shuffle_ps(inv, inv, _MM_SHUFFLE(1, 0, 0, 0))));
        _mm_storeu_ps(q + 4, _mm_mul_ps(v1, _mm_shuffle_ps(inv, inv, _MM_SHUFFLE(2, 2, 1, 1))));
        _mm_storeu_ps(q + 8, _mm_mul_ps(v2, _mm_shuffle_ps(inv, inv, _MM_SHUFFLE(3, 3, 3, 2))));
    }
#endif
    for (; i < count; i++) {
        float *q = v + i * 3;
        float l2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
        float inv = l2 > 0 ? 1.0f / sqrtf(l2) : 0.0f;
        q[0] *= inv;
        q[1] *= inv;
        q[2] *= inv;
    }
}

/* The rows' states down the rows. A row's state is its polynomial in u as
 * forward differences with step h from u = 0: f = a_0, Δ = a_1 h + a_2 h^2
 * + a_3 h^3, Δ² = 2 a_2 h^2 + 6 a_3 h^3, Δ³ = 6 a_3 h^3 (xyz each), and as
 * every a_k is a polynomial in v, so is each state component: its own
 * forward differences in v (t[r] = Δ^r in v, 12 doubles each) step it from
 * row to row (§8.14 in two directions). Double precision: these run over
 * all rows, at a few additions per row. */
static void pn_row_states(const pn_rows *rows, double h, double t[4][12])
{
    double h2 = h * h, h3 = h2 * h;
    const double(*c0)[3] = rows->c[0], (*c1)[3] = rows->c[1], (*c2)[3] = rows->c[2], (*c3)[3] = rows->c[3];
    bool cubic = rows->degree == 3;
    /* Straight-line per coordinate, the degree tested once: the per-triangle
     * setup is a third of a small triangle's cost. Only the lanes that
     * pn_row and pn_step_rows read are written. */
    for (int d = 0; d < 3; d++) {
        /* p_kj: coefficient of u^k v^j, from the Bézier controls in v (a
         * cubic field; the normals' quadratic one has zero top terms) */
        double p00 = c0[0][d], p01, p02, p03, p10 = c1[0][d], p11, p12, p20 = c2[0][d], p21, p30;
        if (cubic) {
            p01 = 3 * (c0[1][d] - c0[0][d]);
            p02 = 3 * (c0[2][d] - 2 * c0[1][d] + c0[0][d]);
            p03 = c0[3][d] - 3 * c0[2][d] + 3 * c0[1][d] - c0[0][d];
            p11 = 2 * (c1[1][d] - c1[0][d]);
            p12 = c1[2][d] - 2 * c1[1][d] + c1[0][d];
            p21 = c2[1][d] - c2[0][d];
            p30 = c3[0][d];
        } else {
            p01 = 2 * (c0[1][d] - c0[0][d]);
            p02 = c0[2][d] - 2 * c0[1][d] + c0[0][d];
            p03 = 0;
            p11 = c1[1][d] - c1[0][d];
            p12 = 0;
            p21 = 0;
            p30 = 0;
        }
        /* component m in powers of v (degree 3 - m), then its differences in v:
         * q0 + q1 v + q2 v^2 + q3 v^3 -> q0, ((q3 h + q2) h + q1) h, (6 q3 h + 2 q2) h^2, 6 q3 h^3 */
        t[0][d] = p00;
        t[1][d] = ((p03 * h + p02) * h + p01) * h;
        t[2][d] = (6 * p03 * h + 2 * p02) * h2;
        t[3][d] = 6 * p03 * h3;
        double e0 = h * p10 + h2 * p20 + h3 * p30, e1 = h * p11 + h2 * p21, e2 = h * p12;
        t[0][3 + d] = e0;
        t[1][3 + d] = (e2 * h + e1) * h;
        t[2][3 + d] = 2 * e2 * h2;
        double g0 = 2 * h2 * p20 + 6 * h3 * p30, g1 = 2 * h2 * p21;
        t[0][6 + d] = g0;
        t[1][6 + d] = g1 * h;
        t[0][9 + d] = 6 * h3 * p30;
    }
}

/* One row of `len` points from its position state (f, Δ, Δ², Δ³ in u,
 * xyz each) and, when nrm is given, its normal state (f, Δ, Δ²): f += Δ,
 * Δ += Δ², Δ² += Δ³ per point, in double, rounded to float on output.
 * `spill` allows four-float stores at the last point (whose fourth float
 * the next row overwrites). */
#if defined(__SSE2__)
/* Rows of at most PN_FLOAT_ROW points step in float, xyz in one register:
 * from a start rounded once, at most PN_FLOAT_ROW - 1 additions can drift
 * by a few float ulps of the triangle's size, like the final rounding of a
 * double row; the short rows are where the setup dominates. */
#define PN_FLOAT_ROW 9

static __m128 xyz_from_double(const double *v)
{
    return _mm_movelh_ps(_mm_cvtpd_ps(_mm_loadu_pd(v)), _mm_cvtpd_ps(_mm_load_sd(v + 2)));
}

static void pn_row_float(const double *sp, const double *sn, uint32_t len, bool spill, float *pos, float *nrm)
{
    __m128 f = xyz_from_double(sp), p = xyz_from_double(sp + 3), q = xyz_from_double(sp + 6),
           r = xyz_from_double(sp + 9);
    uint32_t full = spill ? len : len - 1, i = 0;
    if (nrm) {
        __m128 n = xyz_from_double(sn), m = xyz_from_double(sn + 3), k = xyz_from_double(sn + 6);
        for (; i < full; i++) {
            _mm_storeu_ps(pos + (size_t)i * 3, f);
            _mm_storeu_ps(nrm + (size_t)i * 3, n);
            f = _mm_add_ps(f, p);
            p = _mm_add_ps(p, q);
            q = _mm_add_ps(q, r);
            n = _mm_add_ps(n, m);
            m = _mm_add_ps(m, k);
        }
        if (i < len) {
            _mm_storel_pi((__m64 *)(void *)(nrm + (size_t)i * 3), n);
            _mm_store_ss(nrm + (size_t)i * 3 + 2, _mm_movehl_ps(n, n));
        }
    } else {
        for (; i < full; i++) {
            _mm_storeu_ps(pos + (size_t)i * 3, f);
            f = _mm_add_ps(f, p);
            p = _mm_add_ps(p, q);
            q = _mm_add_ps(q, r);
        }
    }
    if (i < len) {
        _mm_storel_pi((__m64 *)(void *)(pos + (size_t)i * 3), f);
        _mm_store_ss(pos + (size_t)i * 3 + 2, _mm_movehl_ps(f, f));
    }
}
#endif

static void pn_row(const double *sp, const double *sn, uint32_t len, bool spill, float *pos, float *nrm)
{
    uint32_t i = 0;
#if defined(__SSE2__)
    if (len <= PN_FLOAT_ROW) {
        pn_row_float(sp, sn, len, spill, pos, nrm);
        return;
    }
    __m128d fxy = _mm_loadu_pd(sp), fz = _mm_load_sd(sp + 2), pxy = _mm_loadu_pd(sp + 3), pz = _mm_load_sd(sp + 5),
            qxy = _mm_loadu_pd(sp + 6), qz = _mm_load_sd(sp + 8), rxy = _mm_loadu_pd(sp + 9), rz = _mm_load_sd(sp + 11);
    uint32_t full = spill ? len : len - 1;
    if (nrm) {
        __m128d nxy = _mm_loadu_pd(sn), nz = _mm_load_sd(sn + 2), mxy = _mm_loadu_pd(sn + 3), mz = _mm_load_sd(sn + 5),
                kxy = _mm_loadu_pd(sn + 6), kz = _mm_load_sd(sn + 8);
        for (; i < full; i++) {
            _mm_storeu_ps(pos + (size_t)i * 3, _mm_movelh_ps(_mm_cvtpd_ps(fxy), _mm_cvtpd_ps(fz)));
            _mm_storeu_ps(nrm + (size_t)i * 3, _mm_movelh_ps(_mm_cvtpd_ps(nxy), _mm_cvtpd_ps(nz)));
            fxy = _mm_add_pd(fxy, pxy);
            fz = _mm_add_pd(fz, pz);
            pxy = _mm_add_pd(pxy, qxy);
            pz = _mm_add_pd(pz, qz);
            qxy = _mm_add_pd(qxy, rxy);
            qz = _mm_add_pd(qz, rz);
            nxy = _mm_add_pd(nxy, mxy);
            nz = _mm_add_pd(nz, mz);
            mxy = _mm_add_pd(mxy, kxy);
            mz = _mm_add_pd(mz, kz);
        }
        if (i < len) {
            double f[4];
            _mm_storeu_pd(f, nxy);
            _mm_storeu_pd(f + 2, nz);
            for (int d = 0; d < 3; d++)
                nrm[(size_t)i * 3 + d] = (float)f[d];
        }
    } else {
        for (; i < full; i++) {
            _mm_storeu_ps(pos + (size_t)i * 3, _mm_movelh_ps(_mm_cvtpd_ps(fxy), _mm_cvtpd_ps(fz)));
            fxy = _mm_add_pd(fxy, pxy);
            fz = _mm_add_pd(fz, pz);
            pxy = _mm_add_pd(pxy, qxy);
            pz = _mm_add_pd(pz, qz);
            qxy = _mm_add_pd(qxy, rxy);
            qz = _mm_add_pd(qz, rz);
        }
    }
    if (i < len) {
        double f[4];
        _mm_storeu_pd(f, fxy);
        _mm_storeu_pd(f + 2, fz);
        for (int d = 0; d < 3; d++)
            pos[(size_t)i * 3 + d] = (float)f[d];
    }
#else
    double f[3], p[3], q[3], r[3], n[3], m[3], k[3];
    for (int d = 0; d < 3; d++) {
        f[d] = sp[d];
        p[d] = sp[3 + d];
        q[d] = sp[6 + d];
        r[d] = sp[9 + d];
        n[d] = nrm ? sn[d] : 0;
        m[d] = nrm ? sn[3 + d] : 0;
        k[d] = nrm ? sn[6 + d] : 0;
    }
    (void)spill;
    for (; i < len; i++)
        for (int d = 0; d < 3; d++) {
            pos[(size_t)i * 3 + d] = (float)f[d];
            f[d] += p[d];
            p[d] += q[d];
            q[d] += r[d];
            if (nrm) {
                nrm[(size_t)i * 3 + d] = (float)n[d];
                n[d] += m[d];
                m[d] += k[d];
            }
        }
#endif
}

/* The next row's state: t[0] += t[1], t[1] += t[2], ... Row state
 * component m (f, Δ, Δ², Δ³ in u) has degree `degree` - m in v, so its
 * differences above that order are zero and are not added. */
static void add_lanes(double *a, const double *b, int n)
{
    int l = 0;
#if defined(__SSE2__)
    for (; l + 2 <= n; l += 2)
        _mm_storeu_pd(a + l, _mm_add_pd(_mm_loadu_pd(a + l), _mm_loadu_pd(b + l)));
#endif
    for (; l < n; l++)
        a[l] += b[l];
}

static void pn_step_rows(double t[4][12], int degree)
{
    if (degree == 3) {
        add_lanes(t[0], t[1], 9);
        add_lanes(t[1], t[2], 6);
        add_lanes(t[2], t[3], 3);
    } else {
        add_lanes(t[0], t[1], 6);
        add_lanes(t[1], t[2], 3);
    }
}

/* The grid row by row, each row by forward differencing in u from a state
 * that is itself forward-differenced down the rows (§8.14 in two
 * directions), so a row costs a dozen additions to set up. */
static void pn_grid_impl(const geo_pn_triangle *tri, uint32_t level, float *pos, float *nrm, bool linear_normals)
{
    double h = 1.0 / level, tp[4][12], tn[4][12];
    pn_rows rows;
    pn_rows_cubic(tri, &rows);
    pn_row_states(&rows, h, tp);
    if (nrm) {
        pn_rows_normal(tri, linear_normals, &rows);
        pn_row_states(&rows, h, tn);
    }
    size_t start = 0;
    for (uint32_t j = 0; j <= level; j++) {
        uint32_t len = level - j + 1;
        bool spill = j < level;
        pn_row(tp[0], tn[0], len, spill, pos + start * 3, nrm ? nrm + start * 3 : NULL);
        pn_step_rows(tp, 3);
        if (nrm)
            pn_step_rows(tn, 2);
        start += len;
    }
    if (nrm)
        normalize_xyz(nrm, start);
}

void geo_pn_grid(const geo_pn_triangle *t, uint32_t level, float *positions, float *normals)
{
    if (level == 0)
        return;
    pn_grid_impl(t, level, positions, normals, false);
}

/* Edge e of a PN triangle evaluated in its canonical orientation (the
 * endpoint with the smaller (position, normal) first) at t = k / level, so
 * both triangles sharing it produce the same bits. Writes positions and
 * normals of the level + 1 points in the triangle's own edge direction. */
static void pn_canonical_edge(const float pa[3], const float na[3], const float pb[3], const float nb[3],
                              uint32_t level, bool linear_normals, float *pos_out, float *nrm_out, size_t stride_pts,
                              bool reverse_out)
{
    bool swap = false;
    for (int d = 0; d < 6; d++) {
        float x = d < 3 ? pa[d] : na[d - 3], y = d < 3 ? pb[d] : nb[d - 3];
        if (x != y) {
            swap = y < x;
            break;
        }
    }
    const float *p0 = swap ? pb : pa, *n0 = swap ? nb : na, *p1 = swap ? pa : pb, *n1 = swap ? na : nb;
    double A[3], B[3], NA[3], NB[3], c[12], nm[3];
    for (int d = 0; d < 3; d++) {
        A[d] = p0[d];
        B[d] = p1[d];
        NA[d] = n0[d];
        NB[d] = n1[d];
    }
    geo_d3_normalize(NA);
    geo_d3_normalize(NB);
    memcpy(c, A, sizeof A);
    pn_edge_point(A, NA, B, c + 3);
    pn_edge_point(B, NB, A, c + 6);
    memcpy(c + 9, B, sizeof B);
    pn_edge_normal(A, NA, B, NB, nm);
    for (uint32_t k = 0; k <= level; k++) {
        double t = (double)k / level, p[3], n[3], s = 1.0 - t;
        geo_bezier_eval_cubic(c, t, p);
        for (int d = 0; d < 3; d++)
            n[d] = linear_normals ? s * NA[d] + t * NB[d] : NA[d] * s * s + NB[d] * t * t + nm[d] * s * t;
        geo_d3_normalize(n);
        uint32_t idx = swap ? level - k : k;
        if (reverse_out)
            idx = level - idx;
        float *po = pos_out + (size_t)idx * stride_pts * 3;
        for (int d = 0; d < 3; d++) {
            po[d] = (float)p[d];
            if (nrm_out)
                nrm_out[(size_t)idx * stride_pts * 3 + d] = (float)n[d];
        }
        canonical_zero(po);
    }
}

static geo_status pn_prepare(const geo_mesh *in, geo_mesh **work)
{
    geo_status s = geo_mesh_copy(in, work);
    if (s)
        return s;
    geo_mesh *m = *work;
    if (!geo_mesh_is_triangles(m))
        s = geo_mesh_triangulate_fan(m);
    if (!s && !m->normals) {
        geo_normal_options no = geo_normal_options_default();
        no.weight = GEO_NORMAL_WEIGHT_ANGLE;
        s = geo_mesh_compute_normals(m, &no);
    }
    if (s) {
        geo_mesh_destroy(m);
        *work = NULL;
    }
    return s;
}

/* Bytes at the peak of a tessellation of `tris` triangles: the working copy
 * of the input (triangulated, with normals), the builder's arrays and weld
 * table sized for every point, one triangle's grid, and the output mesh the
 * builder's arrays are copied into. Vertices are counted before welding,
 * an upper bound. */
static uint64_t pn_bytes(const geo_mesh *mesh, uint64_t tris, const geo_pn_options *o)
{
    uint64_t L = o->level, per = geo_sat_mul(L + 1, L + 2) / 2, normals = o->no_normals ? 0 : 12;
    uint64_t points = geo_sat_mul(tris, per), small = geo_sat_mul(tris, L * L);
    uint64_t b = geo_sat_mul_add(0, mesh->vertex_count, 32);          /* the working copy */
    b = geo_sat_mul_add(b, tris, 16);
    b = geo_sat_mul_add(b, points, 12 + normals);                    /* builder: vertices */
    b = geo_sat_mul_add(b, small, 3 * 4 + 1);                        /* builder: corners, face sizes */
    b = geo_sat_mul_add(b, geo_sat_mul(tris, 3 * L), 4 * 8);         /* builder: weld table */
    b = geo_sat_mul_add(b, per, 4 + 24);                             /* grid map, one triangle's grid */
    b = geo_sat_mul_add(b, points, 12 + normals);                    /* the output mesh */
    b = geo_sat_mul_add(b, small, 3 * 4 + 4);
    return geo_sat_add(b, b / 32); /* the allocator's rounding and the pages it keeps: measured under 3% */
}

/* The level is usable and the output stays within the vertex and memory limits. */
static geo_status pn_check(const geo_mesh *mesh, const geo_pn_options *o)
{
    if (o->level == 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "pn: level must be at least 1");
    uint64_t limit = o->max_vertices ? o->max_vertices : DEFAULT_MAX_VERTICES;
    if (limit > UINT32_MAX)
        limit = UINT32_MAX;
    geo_status s = geo_mesh_check(mesh);
    if (s)
        return s;
    uint64_t tris = geo_mesh_triangle_count(mesh);
    if (tris == 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "pn: the mesh has no faces");
    uint64_t per = geo_sat_mul((uint64_t)o->level + 1, (uint64_t)o->level + 2) / 2;
    char v[32], f[32];
    s = geo_check_memory(pn_bytes(mesh, tris, o), o->memory_limit,
                         "pn: level %u on %llu triangles would make %s vertices and %s triangles", o->level,
                         (unsigned long long)tris, geo_count_text(geo_sat_mul(tris, per), v, sizeof v),
                         geo_count_text(geo_sat_mul(tris, (uint64_t)o->level * o->level), f, sizeof f));
    if (s)
        return s;
    if (o->level > (1u << 20) || tris * per > limit)
        return geo_fail(GEO_ERR_LIMIT, "pn: level %u gives %llu vertices for %llu triangles (limit %llu); use a lower level",
                        o->level, (unsigned long long)(o->level > (1u << 20) ? UINT64_MAX : tris * per),
                        (unsigned long long)tris, (unsigned long long)limit);
    return GEO_OK;
}

/* One triangle's points (grid and shared edges), reused by every triangle. */
typedef struct pn_scratch {
    const geo_allocator *allocator;
    size_t grid_bytes, edge_bytes;
    float *pos, *nrm, *edge_pos, *edge_nrm;
} pn_scratch;

static geo_status pn_scratch_init(pn_scratch *sc, const geo_allocator *a, uint64_t per, uint32_t level)
{
    sc->allocator = a;
    sc->grid_bytes = (size_t)per * 3 * sizeof(float);
    sc->edge_bytes = ((size_t)level + 1) * 3 * sizeof(float);
    sc->pos = geo_alloc(a, sc->grid_bytes);
    sc->nrm = geo_alloc(a, sc->grid_bytes);
    sc->edge_pos = geo_alloc(a, sc->edge_bytes);
    sc->edge_nrm = geo_alloc(a, sc->edge_bytes);
    return sc->pos && sc->nrm && sc->edge_pos && sc->edge_nrm ? GEO_OK : geo_fail_oom();
}

static void pn_scratch_free(pn_scratch *sc)
{
    geo_free(sc->allocator, sc->pos, sc->grid_bytes);
    geo_free(sc->allocator, sc->nrm, sc->grid_bytes);
    geo_free(sc->allocator, sc->edge_pos, sc->edge_bytes);
    geo_free(sc->allocator, sc->edge_nrm, sc->edge_bytes);
}

/* Border from the shared edges: P1->P2 is row 0; P2->P3 is the last point
 * of each row; P3->P1 is the first point of each row, so they are written
 * point by point through the row starts. */
static void pn_shared_border(const float P[3][3], const float N[3][3], uint32_t L, bool linear_normals,
                             pn_scratch *sc)
{
    for (int e = 0; e < 3; e++) {
        int a = e, bidx = (e + 1) % 3;
        pn_canonical_edge(P[a], N[a], P[bidx], N[bidx], L, linear_normals, sc->edge_pos, sc->edge_nrm, 1, false);
        for (uint32_t k = 0; k <= L; k++) {
            size_t g;
            if (e == 0)
                g = k; /* row 0, i = k */
            else if (e == 1) {
                uint32_t j = k; /* from P2 (i=L, j=0) to P3 (i=0, j=L) */
                g = (size_t)j * (L + 1) - (j ? (size_t)j * (j - 1) / 2 : 0) + (L - j);
            } else {
                uint32_t j = L - k; /* from P3 (j=L) to P1 (j=0), i = 0 */
                g = (size_t)j * (L + 1) - (j ? (size_t)j * (j - 1) / 2 : 0);
            }
            memcpy(sc->pos + g * 3, sc->edge_pos + (size_t)k * 3, 12);
            memcpy(sc->nrm + g * 3, sc->edge_nrm + (size_t)k * 3, 12);
        }
    }
}

/* The triangle's points as vertices (the border welded), then its cells. */
static void pn_emit(mesh_builder *b, const pn_scratch *sc, uint32_t L, bool normals)
{
    size_t g = 0;
    for (uint32_t j = 0; j <= L; j++)
        for (uint32_t i = 0; i + j <= L; i++, g++) {
            bool border = j == 0 || i == 0 || i + j == L;
            mesh_builder_vertex(b, sc->pos + g * 3, normals ? sc->nrm + g * 3 : NULL, NULL, border, &b->map[g]);
        }
    for (uint32_t j = 0; j < L; j++) {
        size_t r0 = (size_t)j * (L + 1) - (j ? (size_t)j * (j - 1) / 2 : 0);
        size_t r1 = r0 + (L - j + 1);
        for (uint32_t i = 0; i + j < L; i++) {
            uint32_t up[3] = {b->map[r0 + i], b->map[r0 + i + 1], b->map[r1 + i]};
            mesh_builder_cell(b, up, 3, false);
            if (i + j + 1 < L) {
                uint32_t down[3] = {b->map[r0 + i + 1], b->map[r1 + i + 1], b->map[r1 + i]};
                mesh_builder_cell(b, down, 3, false);
            }
        }
    }
}

/* Face f of the work mesh: its PN triangle's grid with the shared edges'
 * canonical points on its border, into the builder. */
static void pn_triangle(const geo_mesh *work, uint32_t f, const geo_pn_options *o, pn_scratch *sc, mesh_builder *b)
{
    const uint32_t *c = geo_mesh_face(work, f);
    float P[3][3], N[3][3], pf[9], nf[9];
    for (int k = 0; k < 3; k++) {
        memcpy(P[k], work->positions + (size_t)c[k] * 3, sizeof P[k]);
        memcpy(N[k], work->normals + (size_t)c[k] * 3, sizeof N[k]);
        memcpy(pf + k * 3, P[k], sizeof P[k]);
        memcpy(nf + k * 3, N[k], sizeof N[k]);
    }
    geo_pn_triangle tri;
    geo_pn_control_points(pf, nf, &tri);
    pn_grid_impl(&tri, o->level, sc->pos, sc->nrm, o->linear_normals);
    pn_shared_border((const float(*)[3])P, (const float(*)[3])N, o->level, o->linear_normals, sc);
    pn_emit(b, sc, o->level, !o->no_normals);
}

static bool mesh_finite(const geo_mesh *m)
{
    float sum = 0; /* a non-finite term makes it NaN or infinite */
    for (size_t i = 0; i < (size_t)m->vertex_count * 3; i++)
        sum += m->positions[i] * 0.0f + (m->normals ? m->normals[i] * 0.0f : 0.0f);
    for (size_t i = 0; m->uvs && i < (size_t)m->vertex_count * 2; i++)
        sum += m->uvs[i] * 0.0f;
    return sum == 0.0f;
}

geo_status geo_pn_tessellate(const geo_mesh *mesh, const geo_pn_options *options, geo_mesh **out, geo_pn_stats *stats)
{
    *out = NULL;
    geo_pn_options o = options ? *options : geo_pn_options_default();
    /* check the level and the output size */
    geo_status s = pn_check(mesh, &o);
    if (s)
        return s;
    /* a triangle mesh with normals to work on */
    geo_mesh *work;
    s = pn_prepare(mesh, &work);
    if (s)
        return s;
    geo_pn_stats st;
    memset(&st, 0, sizeof st);
    st.triangles_in = work->face_count;
    const geo_allocator *a = work->allocator; /* the input mesh's */
    uint64_t per = ((uint64_t)o.level + 1) * ((uint64_t)o.level + 2) / 2;
    uint64_t total = (uint64_t)work->face_count * per;
    uint64_t small = (uint64_t)work->face_count * o.level * o.level;
    /* scratch for one triangle, the builder sized for all */
    mesh_builder b;
    memset(&b, 0, sizeof b);
    pn_scratch sc;
    memset(&sc, 0, sizeof sc);
    s = pn_scratch_init(&sc, a, per, o.level);
    if (!s)
        s = geo_mesh_builder_init(&b, a, total, small, small * 3, !o.no_normals, false, per, true,
                                  (uint64_t)work->face_count * 3 * o.level);
    double t0 = geo_cpu_seconds();
    /* each triangle: grid, shared edges, vertices and cells */
    for (uint32_t f = 0; f < work->face_count && !s; f++) {
        pn_triangle(work, f, &o, &sc, &b);
        st.points_evaluated += per;
    }
    /* the mesh, welded border normals normalised */
    geo_mesh *result = NULL;
    if (!s)
        s = geo_mesh_builder_finish(&b, &result);
    st.seconds = geo_cpu_seconds() - t0;
    pn_scratch_free(&sc);
    geo_mesh_builder_free(&b);
    geo_mesh_destroy(work);
    /* The cubic patches reach past the control net's hull by the normals'
     * offsets: near float's range a point or normal may overflow. That is
     * the input's doing, said here rather than by a writer later. */
    if (!s && !mesh_finite(result)) {
        geo_mesh_destroy(result);
        s = geo_fail(GEO_ERR_INVALID_DATA, "pn: the input's coordinates overflow float in the curved triangles; "
                                           "scale the mesh down");
    }
    if (s)
        return s;
    st.vertices = result->vertex_count;
    st.faces = result->face_count;
    if (stats)
        *stats = st;
    *out = result;
    return GEO_OK;
}
