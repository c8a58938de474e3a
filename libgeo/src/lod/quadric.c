/* Quadrics and edge costs (book §13.8; Garland & Heckbert 1997, with the
 * attribute terms of Hoppe 1999): the optimum of a summed quadric, the
 * attribute quadrics, the general edge cost and the batched costing of a
 * pass's edges (four at a time with AVX). */
#include <string.h>
#if defined(__SSE2__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include "lod/lod_state.h"

/* The position minimising q: solves A p = -b by Cramer's rule when A is well
 * conditioned relative to its scale (otherwise the minimum is a line or a
 * plane and the caller picks a point on the edge). */
static bool quadric_optimum(const quadric *q, double p[3])
{
    double c00 = q->a11 * q->a22 - q->a12 * q->a12;
    double c01 = q->a02 * q->a12 - q->a01 * q->a22;
    double c02 = q->a01 * q->a12 - q->a02 * q->a11;
    double det = q->a00 * c00 + q->a01 * c01 + q->a02 * c02;
    double scale = q->a00 + q->a11 + q->a22;
    if (!(fabs(det) > LOD_SINGULAR_DETERMINANT * scale * scale * scale))
        return false;
    double c11 = q->a00 * q->a22 - q->a02 * q->a02;
    double c12 = q->a01 * q->a02 - q->a00 * q->a12;
    double c22 = q->a00 * q->a11 - q->a01 * q->a01;
    double inv = -1.0 / det;
    p[0] = inv * (c00 * q->b0 + c01 * q->b1 + c02 * q->b2);
    p[1] = inv * (c01 * q->b0 + c11 * q->b1 + c12 * q->b2);
    p[2] = inv * (c02 * q->b0 + c12 * q->b1 + c22 * q->b2);
    return isfinite(p[0] + p[1] + p[2]);
}

/* ---- attribute quadrics ---------------------------------------------- */

/* With each attribute at its best value for a position p, s_j = (G_j.p +
 * D_j) / W, the attribute part of the error is a quadric in p alone:
 * subtract sum_j (G_j.p + D_j)^2 / W from the summed face terms (Hoppe 1999,
 * section 4, with the attributes eliminated). */
static void attribute_reduce(const lod *s, uint32_t a, uint32_t b, quadric *q)
{
    const double *qa = s->attr_q + (size_t)a * s->attr_stride, *qb = s->attr_q + (size_t)b * s->attr_stride;
    double area = qa[s->attr_stride - 1] + qb[s->attr_stride - 1];
    if (!(area > 0))
        return;
    for (uint32_t j = 0; j < s->attr_channels; j++) {
        double inv = 1 / (s->attr_w[j] * area);
        double g0 = qa[j * 4] + qb[j * 4], g1 = qa[j * 4 + 1] + qb[j * 4 + 1], g2 = qa[j * 4 + 2] + qb[j * 4 + 2];
        double d = qa[j * 4 + 3] + qb[j * 4 + 3];
        q->a00 -= g0 * g0 * inv;
        q->a01 -= g0 * g1 * inv;
        q->a02 -= g0 * g2 * inv;
        q->a11 -= g1 * g1 * inv;
        q->a12 -= g1 * g2 * inv;
        q->a22 -= g2 * g2 * inv;
        q->b0 -= g0 * d * inv;
        q->b1 -= g1 * d * inv;
        q->b2 -= g2 * d * inv;
        q->c -= d * d * inv;
    }
}

/* Adds face v with area `area` to its vertices' attribute sums and, through each channel's in-plane linear fit, to their
 * quadrics. */
void geo_lod_attribute_add_face(lod *s, const uint32_t v[3], double area)
{
    const float *p0 = s->pos + (size_t)v[0] * 3, *p1 = s->pos + (size_t)v[1] * 3, *p2 = s->pos + (size_t)v[2] * 3;
    double e1[3] = {(double)p1[0] - p0[0], (double)p1[1] - p0[1], (double)p1[2] - p0[2]};
    double e2[3] = {(double)p2[0] - p0[0], (double)p2[1] - p0[1], (double)p2[2] - p0[2]};
    double m11 = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2], m12 = e1[0] * e2[0] + e1[1] * e2[1] + e1[2] * e2[2];
    double m22 = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2];
    double det = m11 * m22 - m12 * m12;
    if (!(det > 0))
        return;
    for (uint32_t j = 0; j < s->attr_channels; j++) {
        const float *src = s->attr_src[j];
        uint32_t step = s->attr_step[j];
        double w = area * s->attr_w[j];
        double s0 = src[(size_t)v[0] * step], s1 = src[(size_t)v[1] * step], s2 = src[(size_t)v[2] * step];
        /* g = alpha e1 + beta e2 with g.e1 = s1 - s0, g.e2 = s2 - s0. */
        double r1 = s1 - s0, r2 = s2 - s0;
        double alpha = (m22 * r1 - m12 * r2) / det, beta = (m11 * r2 - m12 * r1) / det;
        double g[3] = {alpha * e1[0] + beta * e2[0], alpha * e1[1] + beta * e2[1], alpha * e1[2] + beta * e2[2]};
        double d = s0 - (g[0] * p0[0] + g[1] * p0[1] + g[2] * p0[2]);
        for (int k = 0; k < 3; k++) {
            quadric *q = &s->q[v[k]];
            /* w (g.p + d - s)^2 contributes w g g', w g d, w d^2 (the
             * s terms are eliminated in attribute_reduce). */
            q->a00 += w * g[0] * g[0];
            q->a01 += w * g[0] * g[1];
            q->a02 += w * g[0] * g[2];
            q->a11 += w * g[1] * g[1];
            q->a12 += w * g[1] * g[2];
            q->a22 += w * g[2] * g[2];
            q->b0 += w * g[0] * d;
            q->b1 += w * g[1] * d;
            q->b2 += w * g[2] * d;
            q->c += w * d * d;
            double *aq = s->attr_q + (size_t)v[k] * s->attr_stride;
            aq[j * 4] += w * g[0];
            aq[j * 4 + 1] += w * g[1];
            aq[j * 4 + 2] += w * g[2];
            aq[j * 4 + 3] += w * d;
        }
    }
    /* The area is shared: a channel's weight sum is attr_w[j] times it. */
    for (int k = 0; k < 3; k++)
        s->attr_q[(size_t)v[k] * s->attr_stride + s->attr_stride - 1] += area;
}

/* The attribute terms of the summed quadric of a and b when the survivor is
 * v at its own position with its own attributes: sum_j -2 s_j (G_j.p + D_j)
 * + s_j^2 W_j (the w (g.p + d)^2 part is in the position quadric). */
static double attribute_fixed(const lod *s, uint32_t a, uint32_t b, uint32_t v)
{
    const double *qa = s->attr_q + (size_t)a * s->attr_stride, *qb = s->attr_q + (size_t)b * s->attr_stride;
    double area = qa[s->attr_stride - 1] + qb[s->attr_stride - 1];
    const float *p = s->pos + (size_t)v * 3;
    double e = 0;
    for (uint32_t j = 0; j < s->attr_channels; j++) {
        double value = s->attr_src[j][(size_t)v * s->attr_step[j]];
        double fit = (qa[j * 4] + qb[j * 4]) * p[0] + (qa[j * 4 + 1] + qb[j * 4 + 1]) * p[1] +
                     (qa[j * 4 + 2] + qb[j * 4 + 2]) * p[2] + qa[j * 4 + 3] + qb[j * 4 + 3];
        e += -2 * value * fit + value * value * s->attr_w[j] * area;
    }
    return e;
}

void geo_lod_attribute_place(lod *s, uint32_t keep, uint32_t gone, const double p[3])
{
    double *qk = s->attr_q + (size_t)keep * s->attr_stride;
    const double *qg = s->attr_q + (size_t)gone * s->attr_stride;
    double area = qk[s->attr_stride - 1] + qg[s->attr_stride - 1];
    for (uint32_t j = 0; j < s->attr_channels && area > 0; j++) {
        double g0 = qk[j * 4] + qg[j * 4], g1 = qk[j * 4 + 1] + qg[j * 4 + 1], g2 = qk[j * 4 + 2] + qg[j * 4 + 2];
        double d = qk[j * 4 + 3] + qg[j * 4 + 3];
        float value = (float)((g0 * p[0] + g1 * p[1] + g2 * p[2] + d) / (s->attr_w[j] * area));
        if (isfinite(value))
            s->attr_src[j][(size_t)keep * s->attr_step[j]] = value;
    }
    if (s->attr_normals) {
        float *n = s->normals + (size_t)keep * 3;
        float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (len > 0)
            for (int k = 0; k < 3; k++)
                n[k] /= len;
    }
    for (uint32_t i = 0; i < s->attr_stride; i++)
        qk[i] += qg[i];
}


/* Whether a live face at x has y as its next or previous corner (open edge: only one of them). */
static bool has_edge(const lod *s, uint32_t x, uint32_t y, bool *open)
{
    bool out = false, in = false;
    for (uint32_t c = s->first_corner[x]; c != NONE; c = s->next_corner[c]) {
        uint32_t t = c / 3, j = c - t * 3;
        if (s->tri[t * 3] == NONE)
            continue;
        out |= s->tri[t * 3 + next_in_tri[j]] == y;
        in |= s->tri[t * 3 + prev_in_tri[j]] == y;
    }
    *open = out != in;
    return out || in;
}

bool geo_lod_seam_twin(const lod *s, uint32_t a, uint32_t b, uint32_t *a2, uint32_t *b2)
{
    if (s->locked[a] != LOD_SEAM) {
        uint32_t t = a;
        a = b, b = t;
    }
    if (s->locked[a] != LOD_SEAM || !s->locked[b])
        return false;
    bool open;
    if (!has_edge(s, a, b, &open) || !open)
        return false; /* a chord across the seam */
    *a2 = s->wedge[a];
    if (s->locked[b] == LOD_SEAM) {
        *b2 = s->wedge[b];
    } else {
        /* b locked: its wedge next to a's twin. */
        *b2 = NONE;
        for (uint32_t x = s->wedge[b]; x != b && *b2 == NONE; x = s->wedge[x])
            if (has_edge(s, *a2, x, &open) && open)
                *b2 = x;
        if (*b2 == NONE)
            return false;
    }
    return *a2 != b && *b2 != a && has_edge(s, *a2, *b2, &open) && open;
}

/* The quadric's value without the clamp at 0 (a parabola's samples must be exact). */
static double quadric_eval_raw(const quadric *q, double x, double y, double z)
{
    return q->a00 * x * x + q->a11 * y * y + q->a22 * z * z + 2 * (q->a01 * x * y + q->a02 * x * z + q->a12 * y * z) +
           2 * (q->b0 * x + q->b1 * y + q->b2 * z) + q->c;
}

/* The attribute terms of the summed quadric of a and b at p with the
 * survivor's attributes interpolated t of the way from a's to b's (as
 * lerp_attributes sets them): sum_j -2 s_j (G_j.p + D_j) + s_j^2 W_j. */
static double attribute_lerp_terms(const lod *s, uint32_t a, uint32_t b, const double p[3], double t)
{
    const double *qa = s->attr_q + (size_t)a * s->attr_stride, *qb = s->attr_q + (size_t)b * s->attr_stride;
    double area = qa[s->attr_stride - 1] + qb[s->attr_stride - 1];
    double e = 0;
    for (uint32_t j = 0; j < s->attr_channels; j++) {
        double va = s->attr_src[j][(size_t)a * s->attr_step[j]], vb = s->attr_src[j][(size_t)b * s->attr_step[j]];
        double value = va + t * (vb - va);
        double fit = (qa[j * 4] + qb[j * 4]) * p[0] + (qa[j * 4 + 1] + qb[j * 4 + 1]) * p[1] +
                     (qa[j * 4 + 2] + qb[j * 4 + 2]) * p[2] + qa[j * 4 + 3] + qb[j * 4 + 3];
        e += -2 * value * fit + value * value * s->attr_w[j] * area;
    }
    return e;
}

bool geo_lod_is_material_edge(const lod *s, uint32_t a, uint32_t b)
{
    uint32_t first = GEO_NO_MATERIAL;
    bool any = false;
    for (uint32_t c = s->first_corner[a]; c != NONE; c = s->next_corner[c]) {
        uint32_t t = c / 3, j = c - t * 3;
        if (s->tri[t * 3] == NONE ||
            (s->tri[t * 3 + next_in_tri[j]] != b && s->tri[t * 3 + prev_in_tri[j]] != b))
            continue;
        uint32_t m = tri_material(s, t);
        if (any && m != first)
            return true;
        first = m, any = true;
    }
    return false;
}

/* A collapse along a line the surface must keep: a seam, where a and its
 * twin a2 move with b and b2 (a2 = NONE: a material boundary, no twin), to
 * a point of the segment a-b, each side's attributes interpolated along it
 * at the same t. Its error is the position quadric of both sides plus each
 * side's attribute error, a parabola in t (position and attributes are
 * linear in t): sampled at 0, 1/2, 1 and minimised on [0, 1]. t = 1 (onto
 * b) is the only choice when b may not move; halfedge mode takes an end. */
static double line_edge_cost(const lod *s, uint32_t a, uint32_t b, uint32_t a2, uint32_t b2, bool b_fixed,
                             double p[3], uint32_t *keep)
{
    quadric q, q2;
    quadric_sum(&q, &s->q[a], &s->q[b]);
    if (a2 != NONE) {
        quadric_sum(&q2, &s->q[a2], &s->q[b2]);
        quadric_sum(&q, &q, &q2);
    }
    const float *pa = s->pos + (size_t)a * 3, *pb = s->pos + (size_t)b * 3;
    double e[3];
    const double ts[3] = {0, 0.5, 1};
    for (int i = 0; i < 3; i++) {
        double x[3];
        for (int k = 0; k < 3; k++)
            x[k] = pa[k] + ts[i] * ((double)pb[k] - pa[k]);
        e[i] = quadric_eval_raw(&q, x[0], x[1], x[2]);
        if (s->attr_channels)
            e[i] += attribute_lerp_terms(s, a, b, x, ts[i]) + (a2 != NONE ? attribute_lerp_terms(s, a2, b2, x, ts[i]) : 0);
    }
    double t, cost;
    if (b_fixed || s->opt.mode == GEO_LOD_HALFEDGE) {
        t = !b_fixed && e[0] < e[2] ? 0 : 1;
        cost = t == 0 ? e[0] : e[2];
    } else {
        double curve = 2 * (e[0] + e[2] - 2 * e[1]), slope = e[2] - e[0] - curve;
        t = curve > 0 ? -slope / (2 * curve) : (e[0] < e[2] ? 0 : 1);
        t = t < 0 ? 0 : (t > 1 ? 1 : t);
        cost = e[0] + t * (slope + t * curve);
        if (e[0] < cost)
            t = 0, cost = e[0];
        if (e[2] < cost)
            t = 1, cost = e[2];
    }
    /* The survivors: a's side when the point is a itself, else b's. */
    *keep = t == 0 ? a : b;
    for (int k = 0; k < 3; k++)
        p[k] = t == 0 ? pa[k] : (t == 1 ? pb[k] : pa[k] + t * ((double)pb[k] - pa[k]));
    return cost > 0 ? cost : 0;
}

/* edge_cost when edge_cost_free does not apply or gave up. */
double geo_lod_edge_cost_general(const lod *s, uint32_t a, uint32_t b, double p[3], uint32_t *keep)
{
    bool la = s->locked[a], lb = s->locked[b];
    if (la && lb) {
        uint32_t a2, b2;
        if ((s->locked[a] == LOD_SEAM || s->locked[b] == LOD_SEAM) && geo_lod_seam_twin(s, a, b, &a2, &b2)) {
            /* Oriented so that a is a seam vertex (it moves). */
            if (s->locked[a] != LOD_SEAM)
                return line_edge_cost(s, b, a, b2, a2, true, p, keep);
            return line_edge_cost(s, a, b, a2, b2, s->locked[b] != LOD_SEAM, p, keep);
        }
        if ((s->locked[a] == LOD_MATERIAL || s->locked[b] == LOD_MATERIAL) && geo_lod_is_material_edge(s, a, b)) {
            if (s->locked[a] != LOD_MATERIAL)
                return line_edge_cost(s, b, a, NONE, NONE, true, p, keep);
            return line_edge_cost(s, a, b, NONE, NONE, s->locked[b] != LOD_MATERIAL, p, keep);
        }
        return INFINITY; /* locked, or across a seam or a material boundary */
    }
    quadric q;
    quadric_sum(&q, &s->q[a], &s->q[b]);
    const float *pa = s->pos + (size_t)a * 3, *pb = s->pos + (size_t)b * 3;
    if (s->opt.mode == GEO_LOD_HALFEDGE || la || lb) {
        /* The survivor keeps its position and its attributes. */
        double ea = lb ? INFINITY : quadric_eval(&q, pa[0], pa[1], pa[2]); /* b moves onto a */
        double eb = la ? INFINITY : quadric_eval(&q, pb[0], pb[1], pb[2]);
        if (s->attr_channels) {
            ea = lb ? INFINITY : fmax(ea + attribute_fixed(s, a, b, a), 0);
            eb = la ? INFINITY : fmax(eb + attribute_fixed(s, a, b, b), 0);
        }
        const float *t = ea <= eb ? pa : pb;
        *keep = ea <= eb ? a : b;
        for (int k = 0; k < 3; k++)
            p[k] = t[k];
        return ea <= eb ? ea : eb;
    }
    *keep = a;
    if (s->attr_channels)
        attribute_reduce(s, a, b, &q);
    if (quadric_optimum(&q, p)) {
        /* Far from the edge, the optimum of a nearly flat region is noise:
         * keep it within an edge length of the midpoint. */
        float d[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
        float o[3] = {(float)(2 * p[0]) - pa[0] - pb[0], (float)(2 * p[1]) - pa[1] - pb[1],
                      (float)(2 * p[2]) - pa[2] - pb[2]};
        if (o[0] * o[0] + o[1] * o[1] + o[2] * o[2] <= LOD_OPTIMUM_REACH2 * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2])) {
            return quadric_eval(&q, p[0], p[1], p[2]);
        }
    }
    /* Best of the ends and the midpoint. */
    double cand[3][3];
    for (int k = 0; k < 3; k++) {
        cand[0][k] = pa[k];
        cand[1][k] = pb[k];
        cand[2][k] = 0.5 * ((double)pa[k] + pb[k]);
    }
    double best = INFINITY;
    for (int i = 0; i < 3; i++) {
        double e = quadric_eval(&q, cand[i][0], cand[i][1], cand[i][2]);
        if (e < best) {
            best = e;
            memcpy(p, cand[i], sizeof cand[i]);
        }
    }
    return best;
}

/* Fills s->corner_cost[corner[i]] for the edges (a[i], b[i]) leaving them. */
static void cost_corners_scalar(lod *s, const uint32_t *corner, const uint32_t *a, const uint32_t *b, uint32_t n)
{
    for (uint32_t i = 0; i < n; i++) {
        uint32_t keep;
        double p[3];
        s->corner_cost[corner[i]] = cached_cost(edge_cost(s, a[i], b[i], p, &keep));
    }
}

#if defined(__SSE2__) && defined(__GNUC__)
#define LOD_HAVE_AVX_COSTS 1
#define LOD_AVX __attribute__((target("avx"), always_inline)) inline

/* Rows r0..r3 (one edge each) to columns (one quadric term each). */
static LOD_AVX void transpose4_pd(__m256d r[4])
{
    __m256d t0 = _mm256_unpacklo_pd(r[0], r[1]), t1 = _mm256_unpackhi_pd(r[0], r[1]);
    __m256d t2 = _mm256_unpacklo_pd(r[2], r[3]), t3 = _mm256_unpackhi_pd(r[2], r[3]);
    r[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
    r[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
    r[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
    r[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}

/* edge_cost_free for four edges, one per lane, with cached_cost applied:
 * each lane does the scalar code's operations in its order (the build
 * contracts no multiply-add), so the costs have the same bits. Returns the
 * lanes where the fast path held as a bit mask; the others' costs are
 * meaningless, left to edge_cost_general as edge_cost leaves them. */
_Static_assert(offsetof(quadric, b1) == 7 * sizeof(double) && sizeof(quadric) == 11 * sizeof(double),
               "edge_cost_free4 loads a quadric as doubles 0-3, 4-7 and 7-10");

static LOD_AVX int edge_cost_free4(const lod *s, const uint32_t *a, const uint32_t *b, float cost[4])
{
    /* A quadric's terms in three 4-wide loads at offsets 0, 4 and 7 (b1
     * twice), all inside its 11 doubles. */
    __m256d q[3][4];
    __m128 pa[4], pb[4];
    for (int l = 0; l < 4; l++) {
        const double *x = &s->q[a[l]].a00, *y = &s->q[b[l]].a00;
        q[0][l] = _mm256_add_pd(_mm256_loadu_pd(x), _mm256_loadu_pd(y));
        q[1][l] = _mm256_add_pd(_mm256_loadu_pd(x + 4), _mm256_loadu_pd(y + 4));
        q[2][l] = _mm256_add_pd(_mm256_loadu_pd(x + 7), _mm256_loadu_pd(y + 7));
        /* The position array has a float of padding for the last one. */
        pa[l] = _mm_loadu_ps(s->pos + (size_t)a[l] * 3);
        pb[l] = _mm_loadu_ps(s->pos + (size_t)b[l] * 3);
    }
    transpose4_pd(q[0]);
    transpose4_pd(q[1]);
    transpose4_pd(q[2]);
    _MM_TRANSPOSE4_PS(pa[0], pa[1], pa[2], pa[3]);
    _MM_TRANSPOSE4_PS(pb[0], pb[1], pb[2], pb[3]);
    __m256d a00 = q[0][0], a01 = q[0][1], a02 = q[0][2], a11 = q[0][3];
    __m256d a12 = q[1][0], a22 = q[1][1], b0 = q[1][2], b1 = q[1][3];
    __m256d b2 = q[2][1], c = q[2][2];
#define MUL _mm256_mul_pd
#define ADD _mm256_add_pd
#define SUB _mm256_sub_pd
    __m256d c00 = SUB(MUL(a11, a22), MUL(a12, a12)), c01 = SUB(MUL(a02, a12), MUL(a01, a22)),
            c02 = SUB(MUL(a01, a12), MUL(a02, a11));
    __m256d det = ADD(ADD(MUL(a00, c00), MUL(a01, c01)), MUL(a02, c02));
    __m256d scale = ADD(ADD(a00, a11), a22);
    __m256d absdet = _mm256_andnot_pd(_mm256_set1_pd(-0.0), det);
    __m256d tol = MUL(MUL(MUL(_mm256_set1_pd(LOD_SINGULAR_DETERMINANT), scale), scale), scale);
    __m256d regular = _mm256_cmp_pd(absdet, tol, _CMP_GT_OQ); /* false for NaN, as !(x > y) wants */
    __m256d c11 = SUB(MUL(a00, a22), MUL(a02, a02)), c12 = SUB(MUL(a01, a02), MUL(a00, a12)),
            c22 = SUB(MUL(a00, a11), MUL(a01, a01));
    __m256d inv = _mm256_div_pd(_mm256_set1_pd(-1.0), det);
    __m256d p0 = MUL(inv, ADD(ADD(MUL(c00, b0), MUL(c01, b1)), MUL(c02, b2)));
    __m256d p1 = MUL(inv, ADD(ADD(MUL(c01, b0), MUL(c11, b1)), MUL(c12, b2)));
    __m256d p2 = MUL(inv, ADD(ADD(MUL(c02, b0), MUL(c12, b1)), MUL(c22, b2)));
    /* The distance check in float, as the scalar code does it. */
    __m256d two = _mm256_set1_pd(2);
    __m128 d0 = _mm_sub_ps(pb[0], pa[0]), d1 = _mm_sub_ps(pb[1], pa[1]), d2 = _mm_sub_ps(pb[2], pa[2]);
    __m128 o0 = _mm_sub_ps(_mm_sub_ps(_mm256_cvtpd_ps(MUL(two, p0)), pa[0]), pb[0]);
    __m128 o1 = _mm_sub_ps(_mm_sub_ps(_mm256_cvtpd_ps(MUL(two, p1)), pa[1]), pb[1]);
    __m128 o2 = _mm_sub_ps(_mm_sub_ps(_mm256_cvtpd_ps(MUL(two, p2)), pa[2]), pb[2]);
    __m128 off = _mm_add_ps(_mm_add_ps(_mm_mul_ps(o0, o0), _mm_mul_ps(o1, o1)), _mm_mul_ps(o2, o2));
    __m128 len = _mm_add_ps(_mm_add_ps(_mm_mul_ps(d0, d0), _mm_mul_ps(d1, d1)), _mm_mul_ps(d2, d2));
    __m128 near = _mm_cmp_ps(off, _mm_mul_ps(_mm_set1_ps(LOD_OPTIMUM_REACH2), len), _CMP_LE_OQ); /* also false for NaN */
    __m256d e = ADD(ADD(ADD(MUL(MUL(a00, p0), p0), MUL(MUL(a11, p1), p1)), MUL(MUL(a22, p2), p2)),
                    MUL(two, ADD(ADD(MUL(MUL(a01, p0), p1), MUL(MUL(a02, p0), p2)), MUL(MUL(a12, p1), p2))));
    e = ADD(ADD(e, MUL(two, ADD(ADD(MUL(b0, p0), MUL(b1, p1)), MUL(b2, p2)))), c);
#undef MUL
#undef ADD
#undef SUB
    /* e > 0 ? e : 0 (NaN included), then cached_cost, whose isfinite test
     * only infinity can fail here. */
    e = _mm256_and_pd(e, _mm256_cmp_pd(e, _mm256_setzero_pd(), _CMP_GT_OQ));
    __m256d fits = _mm256_cmp_pd(e, _mm256_set1_pd(FLT_MAX), _CMP_LT_OQ);
    _mm_storeu_ps(cost, _mm256_cvtpd_ps(_mm256_blendv_pd(_mm256_set1_pd(INFINITY), e, fits)));
    return _mm256_movemask_pd(regular) & _mm_movemask_ps(near);
}

/* cost_corners_scalar four edges at a time. */
__attribute__((target("avx"))) static void cost_corners_avx(lod *s, const uint32_t *corner, const uint32_t *a,
                                                            const uint32_t *b, uint32_t n)
{
    /* Most meshes have no locked or seam vertex: then no lane needs the look-ups. */
    const uint8_t *locked = s->nv > 0 && (s->any_seam || memchr(s->locked, LOD_LOCKED, s->nv)) ? s->locked : NULL;
    uint32_t i = 0;
    for (; i + 4 <= n; i += 4) {
        /* The ends' quadrics (two cache lines each) for a later batch. */
        for (uint32_t l = i + LOD_PREFETCH_FAR; l < i + LOD_PREFETCH_FAR + 4 && l < n; l++) {
            const char *qa = (const char *)&s->q[a[l]], *qb = (const char *)&s->q[b[l]];
            prefetch(qa), prefetch(qa + LOD_CACHE_LINE), prefetch(qb), prefetch(qb + LOD_CACHE_LINE);
        }
        float cost[4];
        int ok = edge_cost_free4(s, a + i, b + i, cost);
        if (locked) /* any kind but free takes the general path */
            ok &= ~((int)((locked[a[i]] | locked[b[i]]) != 0) | (int)((locked[a[i + 1]] | locked[b[i + 1]]) != 0) << 1 |
                    (int)((locked[a[i + 2]] | locked[b[i + 2]]) != 0) << 2 |
                    (int)((locked[a[i + 3]] | locked[b[i + 3]]) != 0) << 3);
        for (int l = 0; l < 4; l++) {
            if (!(ok >> l & 1)) {
                uint32_t keep;
                double p[3];
                cost[l] = cached_cost(geo_lod_edge_cost_general(s, a[i + l], b[i + l], p, &keep));
            }
            s->corner_cost[corner[i + l]] = cost[l];
        }
    }
    cost_corners_scalar(s, corner + i, a + i, b + i, n - i);
}
#endif

/* Costs the listed edges. The four-wide path covers edge_cost's fast case
 * only, so it runs only where that case can apply. */
void geo_lod_cost_corners(lod *s, const uint32_t *corner, const uint32_t *a, const uint32_t *b, uint32_t n, bool avx)
{
#if defined(LOD_HAVE_AVX_COSTS)
    if (avx && !s->attr_channels && s->opt.mode != GEO_LOD_HALFEDGE) {
        cost_corners_avx(s, corner, a, b, n);
        return;
    }
#endif
    (void)avx;
    cost_corners_scalar(s, corner, a, b, n);
}

bool geo_lod_cpu_has_avx(void)
{
#if defined(LOD_HAVE_AVX_COSTS)
    return __builtin_cpu_supports("avx");
#else
    return false;
#endif
}
