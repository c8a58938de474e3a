/* Edge-collapse simplification driven by quadric error metrics (book §13.8;
 * Garland & Heckbert 1997), with half-edge collapse (the book's vertex
 * removal) for progressive meshes.
 *
 * Working state: triangles as index triples, per-vertex quadrics, and per
 * vertex a singly linked list of the corners that use it (so a collapse
 * re-points b's corners to a in O(degree)). Collapses run in passes: every
 * edge is costed and the edges sorted by cost once per pass (see run_until). */
#define _POSIX_C_SOURCE 200809L
#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#if defined(__GNUC__)
#include <immintrin.h>
#endif
#endif

#include "geo/compare.h"
#include "geo/lod.h"
#include "internal/error.h"
#include "internal/float_text.h"
#include "internal/output.h"

#define NONE UINT32_MAX

geo_lod_options geo_lod_options_default(void)
{
    geo_lod_options o;
    memset(&o, 0, sizeof o);
    return o;
}

/* ---- quadrics ---------------------------------------------------------- */

/* Symmetric 4x4 quadric [A b; b' c] of the squared distances to a set of
 * planes, plus the planes' total weight (to turn cost into a distance). */
typedef struct quadric {
    double a00, a01, a02, a11, a12, a22, b0, b1, b2, c, w;
} quadric;
_Static_assert(offsetof(quadric, w) == 10 * sizeof(double), "quadric_sum adds the ten terms in pairs");

static void quadric_add_plane(quadric *q, double nx, double ny, double nz, double d, double w)
{
    q->a00 += w * nx * nx;
    q->a01 += w * nx * ny;
    q->a02 += w * nx * nz;
    q->a11 += w * ny * ny;
    q->a12 += w * ny * nz;
    q->a22 += w * nz * nz;
    q->b0 += w * nx * d;
    q->b1 += w * ny * d;
    q->b2 += w * nz * d;
    q->c += w * d * d;
    q->w += w;
}

static void quadric_sum(quadric *out, const quadric *x, const quadric *y)
{
#if defined(__SSE2__)
    /* The same eleven additions, two a time: sums run for every face
     * corner and every collapse. */
    const char *a = (const char *)x, *b = (const char *)y;
    char *o = (char *)out;
    for (size_t at = 0; at < offsetof(quadric, w); at += sizeof(__m128d))
        _mm_storeu_pd((double *)(o + at),
                      _mm_add_pd(_mm_loadu_pd((const double *)(a + at)), _mm_loadu_pd((const double *)(b + at))));
    out->w = x->w + y->w;
#else
    out->a00 = x->a00 + y->a00;
    out->a01 = x->a01 + y->a01;
    out->a02 = x->a02 + y->a02;
    out->a11 = x->a11 + y->a11;
    out->a12 = x->a12 + y->a12;
    out->a22 = x->a22 + y->a22;
    out->b0 = x->b0 + y->b0;
    out->b1 = x->b1 + y->b1;
    out->b2 = x->b2 + y->b2;
    out->c = x->c + y->c;
    out->w = x->w + y->w;
#endif
}

static double quadric_eval(const quadric *q, double x, double y, double z)
{
    double e = q->a00 * x * x + q->a11 * y * y + q->a22 * z * z +
               2 * (q->a01 * x * y + q->a02 * x * z + q->a12 * y * z) +
               2 * (q->b0 * x + q->b1 * y + q->b2 * z) + q->c;
    return e > 0 ? e : 0;
}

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
    if (!(fabs(det) > 1e-9 * scale * scale * scale))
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

/* ---- candidate collapses --------------------------------------------- */

typedef struct candidate {
    float cost;
    uint32_t a, b;
    uint32_t stamp; /* the clock when costed: a vertex changed since is stale */
} candidate;

/* ---- working state ----------------------------------------------------- */

/* Corner j's successor and predecessor in its triangle: table look-ups
 * rather than conditionals, which the walks over corners mispredict. */
static const uint8_t next_in_tri[3] = {1, 2, 0}, prev_in_tri[3] = {2, 0, 1};

typedef struct collapse_record {
    uint32_t removed, kept;
} collapse_record;

struct source_grid;

typedef struct lod {
    geo_lod_options opt;
    const geo_mesh *src;
    uint32_t nv, nt;
    float *pos;          /* 3 nv, updated by collapses */
    float *normals, *uvs, *colors; /* copies of the source attributes, or NULL */
    uint32_t *tri;       /* 3 nt; tri[3t] == NONE when dead */
    uint32_t *tri_face;  /* source face of each triangle, kept when the source has groups or materials */
    quadric *q;
    float *area_normal; /* 3 nv: area-weighted normals of the original faces each vertex stands for */
    uint32_t *first_corner, *next_corner;
    uint32_t *touched;   /* clock of the last change of each vertex */
    float *corner_cost;  /* cost of the edge leaving each corner (NaN: to be computed) */
    uint32_t *corner_refused; /* clock when that edge's collapse was refused (NONE: not) */
    uint32_t *ring_touched;   /* clock of the last change in each vertex's 1-ring */
    uint32_t *mark;      /* scratch tags for neighbourhood tests */
    uint8_t *locked, *border, *dead;
    uint32_t clock, tag;
    uint64_t live_tris;
    collapse_record *records;
    uint32_t record_count;
    double max_error_abs, diag;
    double area; /* of the source's triangles */
    double longest_edge; /* how far a source triangle reaches from its first corner; set for queries without the grid */
    float box_lo[3], box_hi[3]; /* the source's bounding box */
    geo_lod_stats *stats;
    /* Big faces can fold over thin parts while every local test passes, so
     * results are also checked against the original surface nearest each
     * face's centroid, through a grid of the source built on first need. */
    struct source_grid *grid;
    uint32_t *grid_corner; /* the grid's corners when the source has polygons (3 per fan triangle) */
    bool deep;         /* collapses also check their new faces against the source */
    /* Attribute error in the quadric (Hoppe 1999): per vertex and attribute
     * channel j, the area-weighted sums G_j (3) and D_j of the faces' linear
     * fits s_j(p) = g_j.p + d_j, then one shared weight sum (attr_stride
     * doubles a vertex); their A, b, c terms are already in q. */
    uint32_t attr_channels, attr_stride;
    double *attr_q;
    float *attr_src[9];   /* channel j reads attr_src[j][v * attr_step[j]] */
    uint32_t attr_step[9];
    double attr_w[9];     /* the channel's weight, in squared diagonals */
    bool attr_normals;    /* normals are channels (renormalised after placing) */
    double worst;      /* largest collapse error so far */
} lod;

static void lod_free(lod *s)
{
    free(s->pos);
    free(s->normals);
    free(s->uvs);
    free(s->colors);
    free(s->tri);
    free(s->tri_face);
    free(s->q);
    free(s->area_normal);
    free(s->first_corner);
    free(s->next_corner);
    free(s->touched);
    free(s->corner_cost);
    free(s->corner_refused);
    free(s->ring_touched);
    free(s->mark);
    free(s->locked);
    free(s->border);
    free(s->dead);
    free(s->records);
    free(s->grid);
    free(s->grid_corner);
    free(s->attr_q);
}

/* LSD radix sort of 64-bit keys on bits [lo, hi), 11 bits a pass: edge
 * lists of big meshes sort several times faster than with qsort. */
static bool radix_sort(uint64_t *keys, size_t n, int lo, int hi, uint64_t *tmp)
{
    if (n < 2)
        return true;
    uint64_t *from = keys, *to = tmp;
    for (int shift = lo; shift < hi; shift += 11) {
        size_t count[2049] = {0};
        for (size_t i = 0; i < n; i++)
            count[((from[i] >> shift) & 2047) + 1]++;
        if (count[((from[0] >> shift) & 2047) + 1] == n)
            continue; /* this digit is the same everywhere */
        for (int i = 0; i < 2048; i++)
            count[i + 1] += count[i];
        for (size_t i = 0; i < n; i++)
            to[count[(from[i] >> shift) & 2047]++] = from[i];
        uint64_t *t = from;
        from = to;
        to = t;
    }
    if (from != keys)
        memcpy(keys, from, n * sizeof *keys);
    return true;
}

/* Seam vertices: several vertices at one position (texture or normal seams
 * split them). They stay where they are so the atlas stays valid. */
static geo_status mark_seams(lod *s)
{
    uint32_t n = s->nv;
    uint64_t *hash = malloc((size_t)(n ? n : 1) * sizeof *hash);
    uint64_t *tmp = malloc((size_t)(n ? n : 1) * sizeof *tmp);
    if (!hash || !tmp) {
        free(hash);
        free(tmp);
        return geo_fail_oom();
    }
    /* Sort vertex ids by a hash of their position bits, then compare runs exactly. */
    for (uint32_t v = 0; v < n; v++) {
        uint32_t bits[3];
        memcpy(bits, s->pos + (size_t)v * 3, sizeof bits);
        uint64_t h = 1469598103934665603ull;
        for (int k = 0; k < 3; k++)
            h = (h ^ (bits[k] == 0x80000000u ? 0 : bits[k])) * 1099511628211ull;
        hash[v] = (h & ~0xffffffffull) | v; /* 32 hash bits + the id: sort once */
    }
    radix_sort(hash, n, 32, 64, tmp);
    free(tmp);
    for (uint32_t i = 0; i < n;) {
        uint32_t j = i + 1;
        while (j < n && (hash[j] >> 32) == (hash[i] >> 32))
            j++;
        for (uint32_t x = i; x < j; x++)
            for (uint32_t y = x + 1; y < j; y++) {
                uint32_t a = (uint32_t)hash[x], b = (uint32_t)hash[y];
                const float *p = s->pos + (size_t)a * 3, *r = s->pos + (size_t)b * 3;
                if (p[0] == r[0] && p[1] == r[1] && p[2] == r[2])
                    s->locked[a] = s->locked[b] = 1;
            }
        i = j;
    }
    free(hash);
    return GEO_OK;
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
static void attribute_add_face(lod *s, const uint32_t v[3], double area)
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

/* The new vertex's attributes: each channel's best value at p. */
static void attribute_place(lod *s, uint32_t keep, uint32_t gone, const double p[3])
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

/* The common case of edge_cost: both ends free, collapse mode, no
 * attribute channels, in registers without building the summed quadric; a
 * singular or far-off optimum takes the general path. (The full evaluation
 * rather than c + b.p at the optimum: that shortcut cancels worse, and the
 * order of near-equal costs matters to the result.) */
static inline bool edge_cost_free(const lod *s, uint32_t a, uint32_t b, double p[3], double *cost)
{
    const quadric *x = &s->q[a], *y = &s->q[b];
    double a00 = x->a00 + y->a00, a01 = x->a01 + y->a01, a02 = x->a02 + y->a02;
    double a11 = x->a11 + y->a11, a12 = x->a12 + y->a12, a22 = x->a22 + y->a22;
    double b0 = x->b0 + y->b0, b1 = x->b1 + y->b1, b2 = x->b2 + y->b2, c = x->c + y->c;
    double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22, c02 = a01 * a12 - a02 * a11;
    double det = a00 * c00 + a01 * c01 + a02 * c02;
    double scale = a00 + a11 + a22;
    if (!(fabs(det) > 1e-9 * scale * scale * scale))
        return false;
    double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12, c22 = a00 * a11 - a01 * a01;
    double inv = -1.0 / det;
    double p0 = inv * (c00 * b0 + c01 * b1 + c02 * b2);
    double p1 = inv * (c01 * b0 + c11 * b1 + c12 * b2);
    double p2 = inv * (c02 * b0 + c12 * b1 + c22 * b2);
    const float *pa = s->pos + (size_t)a * 3, *pb = s->pos + (size_t)b * 3;
    float d0 = pb[0] - pa[0], d1 = pb[1] - pa[1], d2 = pb[2] - pa[2];
    float o0 = (float)(2 * p0) - pa[0] - pb[0], o1 = (float)(2 * p1) - pa[1] - pb[1],
          o2 = (float)(2 * p2) - pa[2] - pb[2];
    if (!(o0 * o0 + o1 * o1 + o2 * o2 <= 4 * (d0 * d0 + d1 * d1 + d2 * d2)))
        return false; /* also NaN */
    p[0] = p0, p[1] = p1, p[2] = p2;
    double e = a00 * p0 * p0 + a11 * p1 * p1 + a22 * p2 * p2 + 2 * (a01 * p0 * p1 + a02 * p0 * p2 + a12 * p1 * p2) +
               2 * (b0 * p0 + b1 * p1 + b2 * p2) + c;
    *cost = e > 0 ? e : 0;
    return true;
}

/* edge_cost when edge_cost_free does not apply or gave up. */
static double edge_cost_general(const lod *s, uint32_t a, uint32_t b, double p[3], uint32_t *keep)
{
    bool la = s->locked[a], lb = s->locked[b];
    if (la && lb)
        return INFINITY;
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
        if (o[0] * o[0] + o[1] * o[1] + o[2] * o[2] <= 4 * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2])) {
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

/* Cost and placement of collapsing edge (a, b); *keep is the surviving
 * index. The common case stays inline: the general path's register saves
 * cost more than the free case's arithmetic. */
static inline double edge_cost(const lod *s, uint32_t a, uint32_t b, double p[3], uint32_t *keep)
{
    double fast;
    if (!s->locked[a] && !s->locked[b] && !s->attr_channels && s->opt.mode != GEO_LOD_HALFEDGE &&
        edge_cost_free(s, a, b, p, &fast)) {
        *keep = a;
        return fast;
    }
    return edge_cost_general(s, a, b, p, keep);
}

static inline void prefetch(const void *p)
{
#if defined(__GNUC__)
    __builtin_prefetch(p);
#else
    (void)p;
#endif
}

/* An edge's cost as run_until caches it per corner: a float, infinite for
 * edges that cannot or should not go. */
static inline float cached_cost(double c)
{
    return isfinite(c) && c < (double)FLT_MAX ? (float)c : INFINITY;
}

static inline void corner_ends(const lod *s, uint32_t corner, uint32_t *a, uint32_t *b)
{
    *a = s->tri[corner];
    *b = s->tri[corner - corner % 3 + next_in_tri[corner % 3]];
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
    __m256d tol = MUL(MUL(MUL(_mm256_set1_pd(1e-9), scale), scale), scale);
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
    __m128 near = _mm_cmp_ps(off, _mm_mul_ps(_mm_set1_ps(4), len), _CMP_LE_OQ); /* also false for NaN */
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
    /* Most meshes have no locked vertex: then no lane needs the look-ups. */
    const uint8_t *locked = s->nv > 0 && memchr(s->locked, 1, s->nv) ? s->locked : NULL;
    uint32_t i = 0;
    for (; i + 4 <= n; i += 4) {
        /* The ends' quadrics (two cache lines each) for a later batch. */
        for (uint32_t l = i + 16; l < i + 20 && l < n; l++) {
            const char *qa = (const char *)&s->q[a[l]], *qb = (const char *)&s->q[b[l]];
            prefetch(qa), prefetch(qa + 64), prefetch(qb), prefetch(qb + 64);
        }
        float cost[4];
        int ok = edge_cost_free4(s, a + i, b + i, cost);
        if (locked) /* the flags are 0 or 1 */
            ok &= ~((locked[a[i]] | locked[b[i]]) | (locked[a[i + 1]] | locked[b[i + 1]]) << 1 |
                    (locked[a[i + 2]] | locked[b[i + 2]]) << 2 | (locked[a[i + 3]] | locked[b[i + 3]]) << 3);
        for (int l = 0; l < 4; l++) {
            if (!(ok >> l & 1)) {
                uint32_t keep;
                double p[3];
                cost[l] = cached_cost(edge_cost_general(s, a[i + l], b[i + l], p, &keep));
            }
            s->corner_cost[corner[i + l]] = cost[l];
        }
    }
    cost_corners_scalar(s, corner + i, a + i, b + i, n - i);
}
#endif

/* Costs the listed edges. The four-wide path covers edge_cost's fast case
 * only, so it runs only where that case can apply. */
static void cost_corners(lod *s, const uint32_t *corner, const uint32_t *a, const uint32_t *b, uint32_t n, bool avx)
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

/* ---- set-up ------------------------------------------------------------ */

static geo_status lod_init(lod *s, const geo_mesh *m, const geo_lod_options *options, geo_lod_stats *stats)
{
    memset(s, 0, sizeof *s);
    s->opt = options ? *options : geo_lod_options_default();
    if (s->opt.border_weight <= 0)
        s->opt.border_weight = 10;
    s->src = m;
    s->stats = stats;
    geo_status st = geo_mesh_check(m);
    if (st)
        return st;
    if (!isfinite(s->opt.target_ratio) || s->opt.target_ratio < 0 || s->opt.target_ratio > 1)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "simplify: the ratio must be in [0, 1]");
    if (!isfinite(s->opt.max_error) || s->opt.max_error < 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "simplify: the error must be finite and non-negative");
    uint64_t nt = geo_mesh_triangle_count(m);
    if (nt > UINT32_MAX / 3)
        return geo_fail(GEO_ERR_LIMIT, "simplify: %llu triangles exceed the limit", (unsigned long long)nt);
    s->nv = m->vertex_count;
    s->nt = (uint32_t)nt;
    size_t nv = s->nv ? s->nv : 1, ntri = s->nt ? s->nt : 1;
    /* One float of padding: the orientation test and the four-wide costing load a position 4 wide. */
    s->pos = malloc((nv * 3 + 1) * sizeof *s->pos);
    s->tri = malloc(ntri * 3 * sizeof *s->tri);
    if (m->group_count || m->face_materials)
        s->tri_face = malloc(ntri * sizeof *s->tri_face);
    s->q = calloc(nv, sizeof *s->q);
    s->area_normal = calloc(nv * 3 + 1, sizeof *s->area_normal);
    s->first_corner = malloc(nv * sizeof *s->first_corner);
    s->next_corner = malloc(ntri * 3 * sizeof *s->next_corner);
    s->touched = calloc(nv, sizeof *s->touched);
    s->corner_cost = malloc(ntri * 3 * sizeof *s->corner_cost);
    s->corner_refused = malloc(ntri * 3 * sizeof *s->corner_refused);
    s->ring_touched = calloc(nv, sizeof *s->ring_touched);
    s->mark = calloc(nv, sizeof *s->mark);
    s->locked = calloc(nv, 1);
    s->border = calloc(nv, 1);
    s->dead = calloc(nv, 1);
    if (m->normals)
        s->normals = malloc(nv * 3 * sizeof(float));
    if (m->uvs)
        s->uvs = malloc(nv * 2 * sizeof(float));
    if (m->colors)
        s->colors = malloc(nv * 4 * sizeof(float));
    if (s->pos)
        s->pos[nv * 3] = 0;
    if (!s->pos || !s->tri || ((m->group_count || m->face_materials) && !s->tri_face) || !s->q || !s->area_normal || !s->first_corner || !s->next_corner || !s->touched || !s->corner_cost || !s->corner_refused || !s->ring_touched ||
        !s->mark || !s->locked || !s->border || !s->dead || (m->normals && !s->normals) || (m->uvs && !s->uvs) ||
        (m->colors && !s->colors))
        return geo_fail_oom();
    memcpy(s->pos, m->positions, (size_t)s->nv * 3 * sizeof(float));
    if (s->normals)
        memcpy(s->normals, m->normals, (size_t)s->nv * 3 * sizeof(float));
    if (s->uvs)
        memcpy(s->uvs, m->uvs, (size_t)s->nv * 2 * sizeof(float));
    if (s->colors)
        memcpy(s->colors, m->colors, (size_t)s->nv * 4 * sizeof(float));

    /* Fan-triangulate; drop triangles with a repeated index (they have no plane). */
    uint32_t t = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        for (uint32_t i = 1; i + 1 < geo_mesh_face_size(m, f); i++) {
            uint32_t x = c[0], y = c[i], z = c[i + 1];
            if (x == y || y == z || x == z)
                continue;
            s->tri[t * 3] = x, s->tri[t * 3 + 1] = y, s->tri[t * 3 + 2] = z;
            if (s->tri_face)
                s->tri_face[t] = f;
            t++;
        }
    }
    s->nt = t;
    s->live_tris = t;
    if (stats) {
        memset(stats, 0, sizeof *stats);
        stats->triangles_in = nt;
        stats->vertices_in = s->nv;
    }

    /* NaN: not costed yet; NONE (all bits set): not refused. Two loops, so
     * that each is a plain fill. */
    for (size_t c = 0; c < (size_t)s->nt * 3; c++)
        s->corner_cost[c] = NAN;
    memset(s->corner_refused, 0xff, (size_t)s->nt * 3 * sizeof *s->corner_refused);
    /* Corner lists. */
    for (uint32_t v = 0; v < s->nv; v++)
        s->first_corner[v] = NONE;
    /* (Big meshes' vertices lie scattered in memory: the loops over
     * triangles fetch the vertex data a few triangles ahead.) */
    for (uint32_t c = s->nt * 3; c-- > 0;) {
        if (c >= 32)
            prefetch(&s->first_corner[s->tri[c - 32]]);
        uint32_t v = s->tri[c];
        s->next_corner[c] = s->first_corner[v];
        s->first_corner[v] = c;
    }

    /* The diagonal as geo_mesh_diagonal gives it, without the bounding
     * sphere geo_mesh_bounds also fits; the box is kept for the source grid. */
    {
        float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
        if (s->nv) {
            memcpy(lo, s->pos, sizeof lo);
            memcpy(hi, s->pos, sizeof hi);
        }
        for (uint32_t v = 1; v < s->nv; v++)
            for (int k = 0; k < 3; k++) {
                float x = s->pos[(size_t)v * 3 + k];
                lo[k] = x < lo[k] ? x : lo[k];
                hi[k] = x > hi[k] ? x : hi[k];
            }
        double d = 0;
        for (int k = 0; k < 3; k++) {
            d += ((double)hi[k] - lo[k]) * ((double)hi[k] - lo[k]);
            s->box_lo[k] = lo[k], s->box_hi[k] = hi[k];
        }
        s->diag = sqrt(d);
    }
    /* Attribute channels that enter the quadric (Hoppe 1999). */
    {
        const float weights[3] = {s->opt.attribute_weights[0], s->opt.attribute_weights[1],
                                  s->opt.attribute_weights[2]};
        float *base[3] = {s->uvs, s->normals, s->colors};
        const uint32_t width[3] = {2, 3, 4};
        for (int kind = 0; kind < 3; kind++) {
            if (!base[kind] || !(weights[kind] > 0) || !isfinite(weights[kind]))
                continue;
            for (uint32_t k = 0; k < width[kind]; k++) {
                uint32_t j = s->attr_channels++;
                s->attr_src[j] = base[kind] + k;
                s->attr_step[j] = width[kind];
                s->attr_w[j] = (double)weights[kind] * (s->diag > 0 ? s->diag * s->diag : 1);
            }
            s->attr_normals |= kind == 1;
        }
        if (s->attr_channels) {
            s->attr_stride = s->attr_channels * 4 + 1;
            s->attr_q = calloc(nv * s->attr_stride, sizeof *s->attr_q);
            if (!s->attr_q)
                return geo_fail_oom();
        }
    }

    /* Face quadrics. Area-weighted planes fit the surface best on average
     * (RMS), but let small features with big normal changes (creases, tips,
     * thin parts: finely tessellated in the source) be cut: their faces carry
     * little area. Down to 1/32 of the input, where the worst distance is
     * made at such features, every face weighs the same (as in Garland and
     * Heckbert's original); coarser results are shaped by the large regions,
     * and there area weights keep folds and big deviations away. The common
     * weight is the mean area, so the costs keep their scale. Attribute
     * errors are area integrals: with them the planes stay area-weighted too,
     * so the user's weights keep their meaning. */
    uint64_t goal = s->opt.target_triangles;
    if (s->opt.target_ratio > 0) {
        uint64_t r = (uint64_t)llround(s->opt.target_ratio * (double)s->nt);
        goal = goal > r ? goal : r;
    }
    double face_weight = 0; /* 0: by area */
    if (goal * 32 > s->nt && !s->attr_channels) {
        for (uint32_t i = 0; i < s->nt; i++) {
            const float *p0 = s->pos + (size_t)s->tri[i * 3] * 3, *p1 = s->pos + (size_t)s->tri[i * 3 + 1] * 3,
                        *p2 = s->pos + (size_t)s->tri[i * 3 + 2] * 3;
            float e1[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
            float e2[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
            float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
            face_weight += 0.5 * sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
        }
        face_weight /= s->nt ? s->nt : 1;
    }
    for (uint32_t i = 0; i < s->nt; i++) {
        for (uint32_t k = 0; i + 8 < s->nt && k < 3; k++) {
            uint32_t ahead = s->tri[(i + 8) * 3 + k];
            const char *q = (const char *)&s->q[ahead];
            prefetch(q), prefetch(q + 64), prefetch(s->area_normal + (size_t)ahead * 3);
            prefetch(s->pos + (size_t)ahead * 3);
        }
        const uint32_t v[3] = {s->tri[i * 3], s->tri[i * 3 + 1], s->tri[i * 3 + 2]};
        const float *p0 = s->pos + (size_t)v[0] * 3, *p1 = s->pos + (size_t)v[1] * 3, *p2 = s->pos + (size_t)v[2] * 3;
        double e1[3] = {(double)p1[0] - p0[0], (double)p1[1] - p0[1], (double)p1[2] - p0[2]};
        double e2[3] = {(double)p2[0] - p0[0], (double)p2[1] - p0[1], (double)p2[2] - p0[2]};
        double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (len == 0)
            continue;
        double area = 0.5 * len;
        s->area += area;
        const float half_n[3] = {(float)(0.5 * n[0]), (float)(0.5 * n[1]), (float)(0.5 * n[2])};
        for (int k = 0; k < 3; k++) {
            float *an = s->area_normal + (size_t)v[k] * 3;
            for (int j = 0; j < 3; j++)
                an[j] += half_n[j];
        }
        for (int k = 0; k < 3; k++)
            n[k] /= len;
        double d = -(n[0] * p0[0] + n[1] * p0[1] + n[2] * p0[2]);
        /* One plane quadric, added to each corner (the same terms
         * quadric_add_plane would form three times). */
        quadric plane = {0};
        quadric_add_plane(&plane, n[0], n[1], n[2], d, face_weight > 0 ? face_weight : area);
        for (int k = 0; k < 3; k++)
            quadric_sum(&s->q[v[k]], &s->q[v[k]], &plane);
        if (s->attr_channels)
            attribute_add_face(s, s->tri + (size_t)i * 3, area);
    }

    /* Edges, from each vertex's corners: an edge used by one triangle is a
     * boundary (constraint plane), by more than two non-manifold (its
     * vertices are locked: the collapse cannot be made safe there). */
    uint32_t *uses = malloc(((size_t)s->nv + 1) * sizeof *uses);
    if (!uses)
        return geo_fail_oom();
    for (uint32_t a = 0; a < s->nv; a++) {
        if (a + 8 < s->nv && s->first_corner[a + 8] != NONE)
            prefetch(s->tri + s->first_corner[a + 8] / 3 * 3);
        uint32_t tag = ++s->tag;
        /* Neighbours met an odd number of times, and whether one was met
         * thrice: when every edge at a is used twice there is nothing to
         * do, and the second walk is skipped (most vertices of a closed
         * surface). */
        int odd = 0;
        bool over = false;
        for (uint32_t c = s->first_corner[a]; c != NONE; c = s->next_corner[c]) {
            uint32_t t = c / 3, j = c - t * 3;
            uint32_t ends[2] = {s->tri[t * 3 + next_in_tri[j]], s->tri[t * 3 + prev_in_tri[j]]};
            for (int k = 0; k < 2; k++) {
                uint32_t b = ends[k];
                uint32_t count = (s->mark[b] == tag ? uses[b] : 0) + 1; /* first meeting starts the count */
                uses[b] = count;
                odd += (int)(count & 1) * 2 - 1;
                over |= count > 2;
                s->mark[b] = tag;
            }
        }
        if (odd == 0 && !over)
            continue;
        for (uint32_t c = s->first_corner[a]; c != NONE; c = s->next_corner[c]) {
            uint32_t t = c / 3, j = c - t * 3;
            uint32_t ends[2] = {s->tri[t * 3 + next_in_tri[j]], s->tri[t * 3 + prev_in_tri[j]]};
            for (int k = 0; k < 2; k++) {
                uint32_t b = ends[k];
                /* Each edge once, from its lower end: only an edge used once
                 * (boundary) or thrice or more (non-manifold) needs work. */
                if (b < a || s->mark[b] != tag || uses[b] == 2) {
                    s->mark[b] = b < a ? s->mark[b] : 0;
                    continue;
                }
                s->mark[b] = 0;
                if (uses[b] > 2)
                    s->locked[a] = s->locked[b] = 1;
                if (uses[b] != 1)
                    continue;
                s->border[a] = s->border[b] = 1;
                /* Boundary constraint plane: through the edge, perpendicular
                 * to its face (t: the edge's only face at a). */
                const uint32_t *x = s->tri + (size_t)t * 3;
                uint32_t other = x[0] != a && x[0] != b ? x[0] : (x[1] != a && x[1] != b ? x[1] : x[2]);
                const float *pa = s->pos + (size_t)a * 3, *pb = s->pos + (size_t)b * 3;
                const float *pc = s->pos + (size_t)other * 3;
                double e[3] = {(double)pb[0] - pa[0], (double)pb[1] - pa[1], (double)pb[2] - pa[2]};
                double f[3] = {(double)pc[0] - pa[0], (double)pc[1] - pa[1], (double)pc[2] - pa[2]};
                double n[3] = {e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]};
                double m[3] = {e[1] * n[2] - e[2] * n[1], e[2] * n[0] - e[0] * n[2], e[0] * n[1] - e[1] * n[0]};
                double len = sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
                if (len == 0)
                    continue;
                for (int i = 0; i < 3; i++)
                    m[i] /= len;
                double d = -(m[0] * pa[0] + m[1] * pa[1] + m[2] * pa[2]);
                double w = s->opt.border_weight * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
                quadric_add_plane(&s->q[a], m[0], m[1], m[2], d, w);
                quadric_add_plane(&s->q[b], m[0], m[1], m[2], d, w);
            }
        }
    }
    free(uses);
    if (s->opt.lock_border)
        for (uint32_t v = 0; v < s->nv; v++)
            s->locked[v] |= s->border[v];
    st = s->opt.keep_seams_free ? GEO_OK : mark_seams(s);
    if (st)
        return st;
    if (stats)
        for (uint32_t v = 0; v < s->nv; v++)
            stats->locked_vertices += s->locked[v];
    return GEO_OK;
}

/* ---- one collapse ------------------------------------------------------ */

static bool tri_dead(const lod *s, uint32_t t)
{
    return s->tri[t * 3] == NONE;
}

static bool agrees_with_source_at(const lod *s, const double n[3], const double p[3], const float *pu,
                                  const float *pw, const uint32_t hint[3]);

#if defined(__SSE2__)
/* The lanes of x y z (w ignored) as the scalar code forms them: each lane
 * the same two products and difference, with one shuffle fewer (the
 * difference is formed one lane early and rotated into place). */
static inline __m128 cross_ps(__m128 a, __m128 b)
{
    __m128 a_yzx = _mm_shuffle_ps(a, a, _MM_SHUFFLE(3, 0, 2, 1)), b_yzx = _mm_shuffle_ps(b, b, _MM_SHUFFLE(3, 0, 2, 1));
    __m128 c = _mm_sub_ps(_mm_mul_ps(a, b_yzx), _mm_mul_ps(a_yzx, b));
    return _mm_shuffle_ps(c, c, _MM_SHUFFLE(3, 0, 2, 1));
}

/* The dot products of four pairs, each summed x, y, then z like the
 * scalar code, lane i holding pair i's. */
static inline __m128 dot3x4_ps(__m128 a0, __m128 b0, __m128 a1, __m128 b1, __m128 a2, __m128 b2, __m128 a3,
                               __m128 b3)
{
    __m128 m0 = _mm_mul_ps(a0, b0), m1 = _mm_mul_ps(a1, b1), m2 = _mm_mul_ps(a2, b2), m3 = _mm_mul_ps(a3, b3);
    __m128 xy01 = _mm_unpacklo_ps(m0, m1), xy23 = _mm_unpacklo_ps(m2, m3);
    __m128 zw01 = _mm_unpackhi_ps(m0, m1), zw23 = _mm_unpackhi_ps(m2, m3);
    __m128 x = _mm_movelh_ps(xy01, xy23), y = _mm_movehl_ps(xy23, xy01), z = _mm_movelh_ps(zw01, zw23);
    return _mm_add_ps(_mm_add_ps(x, y), z);
}
#endif

/* Moving a vertex from `from` to `to`, what the test of each of its
 * triangles reads again: loaded once per walk over the vertex's corners. */
typedef struct vertex_move {
#if defined(__SSE2__)
    __m128 from, to, normal;
#else
    const float *from, *normal;
    float to[3];
#endif
} vertex_move;

static inline vertex_move vertex_move_of(const lod *s, uint32_t v, const float to[3])
{
    vertex_move m;
#if defined(__SSE2__)
    /* Positions and area normals are padded for the fourth lane. */
    m.from = _mm_loadu_ps(s->pos + (size_t)v * 3);
    m.to = _mm_set_ps(0, to[2], to[1], to[0]);
    m.normal = _mm_loadu_ps(s->area_normal + (size_t)v * 3);
#else
    m.from = s->pos + (size_t)v * 3;
    m.normal = s->area_normal + (size_t)v * 3;
    for (int k = 0; k < 3; k++)
        m.to[k] = to[k];
#endif
    return m;
}

/* Whether triangle (v, u, w), with v moving from `from` to `to`, keeps
 * within 90° of its normal and does not degenerate; n1 is its new normal
 * (unnormalised). Single precision is plenty for signs and a 1e-6 ratio of
 * areas. */
static inline bool turn_is_small(const float *from, const float *to, const float *pu, const float *pw, float n1[3])
{
    float e1[3] = {pu[0] - from[0], pu[1] - from[1], pu[2] - from[2]};
    float e2[3] = {pw[0] - from[0], pw[1] - from[1], pw[2] - from[2]};
    float f1[3] = {pu[0] - to[0], pu[1] - to[1], pu[2] - to[2]};
    float f2[3] = {pw[0] - to[0], pw[1] - to[1], pw[2] - to[2]};
    float n0[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    n1[0] = f1[1] * f2[2] - f1[2] * f2[1];
    n1[1] = f1[2] * f2[0] - f1[0] * f2[2];
    n1[2] = f1[0] * f2[1] - f1[1] * f2[0];
    float dot = n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2];
    float l0 = n0[0] * n0[0] + n0[1] * n0[1] + n0[2] * n0[2];
    float l1 = n1[0] * n1[0] + n1[1] * n1[1] + n1[2] * n1[2];
    return dot > 0 && !(l1 <= 1e-12f * l0);
}

/* Whether the moving vertex's triangle (v, u, w), in that winding, stays
 * within 90° of its normal, non-degenerate, and facing the way of the
 * original surface its corners stand for (many small turns can add up to a
 * flip). */
static inline bool turn_keeps_orientation(const lod *s, const vertex_move *m, uint32_t u, uint32_t w)
{
#if defined(__SSE2__)
    __m128 vu = _mm_loadu_ps(s->pos + (size_t)u * 3), vw = _mm_loadu_ps(s->pos + (size_t)w * 3);
    __m128 n0 = cross_ps(_mm_sub_ps(vu, m->from), _mm_sub_ps(vw, m->from));
    __m128 n1 = cross_ps(_mm_sub_ps(vu, m->to), _mm_sub_ps(vw, m->to));
    __m128 o = _mm_add_ps(_mm_add_ps(m->normal, _mm_loadu_ps(s->area_normal + (size_t)u * 3)),
                          _mm_loadu_ps(s->area_normal + (size_t)w * 3));
    __m128 d = dot3x4_ps(n0, n1, n0, n0, n1, n1, n1, o); /* n0.n1, n0.n0, n1.n1, n1.o */
    /* n0.n1 > 0 and n1.o > 0 (lanes 0 and 3), and not n1.n1 <= 1e-12 n0.n0
     * (lane 2), tested all at once. */
    __m128 tiny = _mm_mul_ps(_mm_shuffle_ps(d, d, _MM_SHUFFLE(1, 1, 1, 1)), _mm_set1_ps(1e-12f));
    int pass = (_mm_movemask_ps(_mm_cmpgt_ps(d, _mm_setzero_ps())) & 9) | (_mm_movemask_ps(_mm_cmpnle_ps(d, tiny)) & 4);
    return pass == 13;
#else
    float n1[3];
    if (!turn_is_small(m->from, m->to, s->pos + (size_t)u * 3, s->pos + (size_t)w * 3, n1))
        return false;
    const float *ov = m->normal, *ou = s->area_normal + (size_t)u * 3, *ow = s->area_normal + (size_t)w * 3;
    return n1[0] * (ov[0] + ou[0] + ow[0]) + n1[1] * (ov[1] + ou[1] + ow[1]) + n1[2] * (ov[2] + ou[2] + ow[2]) > 0;
#endif
}

/* The deep test's orientation test: whether moving `v` to p keeps every
 * triangle around v (except those also containing `other`, which vanish)
 * within 90° of its normal and non-degenerate, and agreeing with the source
 * itself rather than with the area normals (coarse vertices stand for
 * regions whose normals nearly cancel). The shallow test is folded into
 * link_condition's walks. */
static bool keeps_orientation_deep(const lod *s, uint32_t v, uint32_t other, const double p[3])
{
    const float *pv = s->pos + (size_t)v * 3;
    const float q[3] = {(float)p[0], (float)p[1], (float)p[2]};
    for (uint32_t c = s->first_corner[v]; c != NONE; c = s->next_corner[c]) {
        uint32_t t = c / 3, j = c - t * 3;
        const uint32_t *x = s->tri + (size_t)t * 3;
        if (x[0] == NONE)
            continue;
        /* v's corner and the two after it, in the triangle's winding. */
        uint32_t u = x[next_in_tri[j]], w = x[prev_in_tri[j]];
        if (u == other || w == other)
            continue;
        const float *pu = s->pos + (size_t)u * 3, *pw = s->pos + (size_t)w * 3;
        float n1f[3];
        if (!turn_is_small(pv, q, pu, pw, n1f))
            return false;
        double n1[3] = {n1f[0], n1f[1], n1f[2]};
        uint32_t hint[3] = {v, u, w};
        if (!agrees_with_source_at(s, n1, p, pu, pw, hint))
            return false;
    }
    return true;
}

/* Drops dead triangles' corners from the list at *link on, and marks the
 * rest changed: each vertex of their triangles sees its refusals expire,
 * and both of the triangle's edges at the corner's vertex are to be
 * costed again. Corners of the removed vertex (repoint) are pointed at
 * keep first. Returns the list's end. */
static inline uint32_t *refresh_corners(lod *s, uint32_t *link, uint32_t keep, bool repoint)
{
    for (uint32_t cn; (cn = *link) != NONE;) {
        uint32_t t = cn / 3, j = cn - t * 3;
        uint32_t *x = s->tri + (size_t)t * 3;
        if (x[0] == NONE) {
            *link = s->next_corner[cn];
            continue;
        }
        link = &s->next_corner[cn];
        if (repoint)
            x[j] = keep;
        /* keep's own is stamped already */
        s->ring_touched[x[next_in_tri[j]]] = s->clock;
        s->ring_touched[x[prev_in_tri[j]]] = s->clock;
        /* Every edge at keep is in one of these faces, named by keep's
         * corner (keep -> next) or the one before it (prev -> keep). */
        s->corner_cost[cn] = NAN;
        s->corner_cost[t * 3 + prev_in_tri[j]] = NAN;
    }
    return link;
}

/* Whether a has a live triangle over the two vertices of x other than b
 * (x being one of b's triangles). */
static bool has_triangle_over(const lod *s, uint32_t a, uint32_t b, const uint32_t *x)
{
    for (uint32_t c = s->first_corner[a]; c != NONE; c = s->next_corner[c]) {
        const uint32_t *y = s->tri + (size_t)(c / 3) * 3;
        if (y[0] == NONE)
            continue;
        int common = 0;
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++)
                common += y[i] == x[k] && x[k] != b;
        if (common == 2)
            return true;
    }
    return false;
}

/* Link condition (Dey et al.): the vertices adjacent to both a and b must be
 * exactly the apexes of the triangles on edge ab; anything else pinches the
 * surface. Also refuses collapses that would stack two triangles on the same
 * three vertices (a tetrahedron's): b of valence three, whose last triangle
 * (b, c, d) would become (a, c, d) where a has that one already. Anywhere
 * else removing a vertex of valence three is valid (its three triangles
 * become one), and coarse results cannot do without it. The walks also prune
 * dead triangles' corners from both lists (a walk cut short leaves the rest
 * for later). With test_turns they also visit every triangle that survives
 * the collapse, with a or b moving to `to`: *turns_ok says whether all of
 * them keep their orientation (turn_keeps_orientation), which spares two
 * more walks over the same corners. */
static bool link_condition(lod *s, uint32_t a, uint32_t b, const float to[3], bool test_turns, bool *turns_ok,
                           uint32_t *shared, uint32_t *shared_count)
{
    uint32_t tag_a = ++s->tag, tag_apex = ++s->tag;
    *shared_count = 0;
    bool flipped = false;
    vertex_move m = vertex_move_of(s, a, to);
    for (uint32_t *link = &s->first_corner[a], c; (c = *link) != NONE;) {
        uint32_t t = c / 3, j = c - t * 3;
        const uint32_t *x = s->tri + t * 3;
        if (x[0] == NONE) {
            *link = s->next_corner[c];
            continue;
        }
        link = &s->next_corner[c];
        /* x[j] is a (a live triangle's corner in v's list sits at v), so
         * the other two corners are the ones to look at. */
        uint32_t ends[2] = {x[next_in_tri[j]], x[prev_in_tri[j]]};
        bool has_b = ends[0] == b || ends[1] == b;
        for (int k = 0; k < 2; k++)
            if (ends[k] != a && ends[k] != b && s->mark[ends[k]] != tag_apex)
                s->mark[ends[k]] = has_b ? tag_apex : tag_a;
        if (has_b) {
            if (*shared_count == 2)
                return false; /* non-manifold edge */
            shared[(*shared_count)++] = t;
        } else if (test_turns && !flipped) {
            flipped = !turn_keeps_orientation(s, &m, ends[0], ends[1]);
        }
    }
    m = vertex_move_of(s, b, to);
    for (uint32_t *link = &s->first_corner[b], c; (c = *link) != NONE;) {
        uint32_t t = c / 3, j = c - t * 3;
        const uint32_t *x = s->tri + t * 3;
        if (x[0] == NONE) {
            *link = s->next_corner[c];
            continue;
        }
        link = &s->next_corner[c];
        uint32_t ends[2] = {x[next_in_tri[j]], x[prev_in_tri[j]]}; /* x[j] is b */
        if (ends[0] == a || ends[1] == a)
            continue;
        int apexes = 0;
        for (int k = 0; k < 2; k++) {
            if (ends[k] == b)
                continue;
            if (s->mark[ends[k]] == tag_a)
                return false; /* a common neighbour that is no apex */
            apexes += s->mark[ends[k]] == tag_apex;
        }
        if (apexes == 2 && has_triangle_over(s, a, b, x))
            return false; /* b's triangle over both apexes would double a's */
        if (test_turns && !flipped)
            flipped = !turn_keeps_orientation(s, &m, ends[0], ends[1]);
    }
    *turns_ok = !flipped;
    return *shared_count > 0;
}

static void lerp_attributes(lod *s, uint32_t keep, uint32_t gone, const double p[3])
{
    const float *pk = s->pos + (size_t)keep * 3, *pg = s->pos + (size_t)gone * 3;
    double d[3] = {(double)pg[0] - pk[0], (double)pg[1] - pk[1], (double)pg[2] - pk[2]};
    double len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    double t = len2 > 0 ? ((p[0] - pk[0]) * d[0] + (p[1] - pk[1]) * d[1] + (p[2] - pk[2]) * d[2]) / len2 : 0;
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    float u = (float)t;
    if (s->uvs)
        for (int k = 0; k < 2; k++)
            s->uvs[(size_t)keep * 2 + k] += u * (s->uvs[(size_t)gone * 2 + k] - s->uvs[(size_t)keep * 2 + k]);
    if (s->colors)
        for (int k = 0; k < 4; k++)
            s->colors[(size_t)keep * 4 + k] += u * (s->colors[(size_t)gone * 4 + k] - s->colors[(size_t)keep * 4 + k]);
    if (s->normals) {
        float *n = s->normals + (size_t)keep * 3;
        const float *g = s->normals + (size_t)gone * 3;
        for (int k = 0; k < 3; k++)
            n[k] += u * (g[k] - n[k]);
        float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (len > 0)
            for (int k = 0; k < 3; k++)
                n[k] /= len;
    }
}

/* Nearest source triangles, for comparing a face with the surface it
 * replaces the way a mesh comparison does (the normal of the source triangle
 * nearest the face's centroid). A uniform grid of the source's fan triangles,
 * binned by centroid: it is built in a few linear passes (a BVH costs ten
 * times as much) and the queries come from few suspicious faces, each
 * starting with a good bound (the source position of one of its vertices). */
typedef struct source_grid {
    float lo[3], inv_h, h, reach; /* reach: largest centroid-to-corner distance */
    uint32_t dim[3], tri_count;
    uint32_t *cell_start; /* dim0 dim1 dim2 + 1 */
    uint32_t *cell_tri;   /* triangles by cell */
    const uint32_t *corner; /* 3 per triangle: source vertex ids */
    float *sphere;        /* 4 per triangle: a ball around it (centre, radius) */
    float *row_reach;     /* per row of cells (along x): the largest radius of its triangles' balls */
} source_grid;

static uint32_t grid_coord(const source_grid *g, float x, int k)
{
    float f = (x - g->lo[k]) * g->inv_h;
    if (!(f > 0))
        return 0;
    /* Converted as signed (one instruction; the value is in range). */
    return f >= (float)(g->dim[k] - 1) ? g->dim[k] - 1 : (uint32_t)(int32_t)f;
}

/* The grid of the source fan triangles. (Their normals are formed again
 * where a query needs one: few are asked for, and the memory is not touched.)
 * The grid only speeds the queries up, whose answers do not depend on how
 * the triangles are binned: the cell size comes from lod_init's area. */
static bool prepare_deep_test(lod *s)
{
    const geo_mesh *m = s->src;
    uint64_t fans = geo_mesh_triangle_count(m);
    if (fans > UINT32_MAX / 4)
        return false;
    uint32_t n = (uint32_t)fans;
    const float *lo = s->box_lo, *hi = s->box_hi;
    /* A triangle mesh's index array already lists the corners. */
    const uint32_t *corner = m->indices;
    if (fans != m->face_count) {
        uint32_t *fan = malloc(((size_t)n + 1) * 3 * sizeof *fan);
        if (!fan)
            return false;
        size_t t = 0;
        for (uint32_t f = 0; f < m->face_count; f++) {
            const uint32_t *c = geo_mesh_face(m, f);
            for (uint32_t i = 1; i + 1 < geo_mesh_face_size(m, f); i++, t++)
                fan[t * 3] = c[0], fan[t * 3 + 1] = c[i], fan[t * 3 + 2] = c[i + 1];
        }
        corner = s->grid_corner = fan;
    }
    uint32_t *cell_of = malloc(((size_t)n + 1) * sizeof *cell_of);
    if (!cell_of)
        return false;
    /* Cells about twice a typical triangle, at most about two per triangle. */
    double ext[3], volume = 1;
    for (int k = 0; k < 3; k++) {
        ext[k] = fmax((double)hi[k] - lo[k], 1e-30);
        volume *= ext[k];
    }
    double h = 2 * sqrt(s->area / (n ? n : 1));
    h = fmax(h, cbrt(volume / (2.0 * (n ? n : 1))));
    h = fmax(h, fmax(ext[0], fmax(ext[1], ext[2])) / 1024);
    uint32_t dim[3] = {1, 1, 1};
    size_t cells = 1;
    for (int k = 0; k < 3 && h > 0 && isfinite(h); k++) {
        dim[k] = (uint32_t)fmin(ext[k] / h + 1, 1024);
        cells *= dim[k];
    }
    size_t bytes = sizeof(source_grid) + (cells + 1 + (size_t)n) * sizeof(uint32_t) +
                   ((size_t)n * 4 + cells / dim[0]) * sizeof(float);
    source_grid *g = h > 0 && isfinite(h) ? malloc(bytes) : NULL;
    if (!g) {
        free(cell_of);
        return false;
    }
    g->cell_start = (uint32_t *)(g + 1);
    g->cell_tri = g->cell_start + cells + 1;
    g->corner = corner;
    g->sphere = (float *)(g->cell_tri + n);
    g->row_reach = g->sphere + (size_t)n * 4;
    memset(g->row_reach, 0, cells / dim[0] * sizeof *g->row_reach);
    for (int k = 0; k < 3; k++)
        g->lo[k] = lo[k], g->dim[k] = dim[k];
    g->h = (float)h;
    g->inv_h = (float)(1 / h);
    g->tri_count = n;
    memset(g->cell_start, 0, (cells + 1) * sizeof *g->cell_start);
    float reach2 = 0;
    for (uint32_t i = 0; i < n; i++) {
        const uint32_t *v = g->corner + (size_t)i * 3;
        const float *p0 = m->positions + (size_t)v[0] * 3, *p1 = m->positions + (size_t)v[1] * 3,
                    *p2 = m->positions + (size_t)v[2] * 3;
        float ctr[3];
        for (int k = 0; k < 3; k++)
            ctr[k] = (p0[k] + p1[k] + p2[k]) * (1.0f / 3);
        const float *pj[3] = {p0, p1, p2};
        float own2 = 0;
        for (int j = 0; j < 3; j++) {
            float d[3] = {pj[j][0] - ctr[0], pj[j][1] - ctr[1], pj[j][2] - ctr[2]};
            float r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            own2 = r2 > own2 ? r2 : own2;
        }
        reach2 = own2 > reach2 ? own2 : reach2;
        /* The triangle's ball: the radius rounded up well past the few
         * ulps the float distances may be off, so it surely holds it. */
        float *b = g->sphere + (size_t)i * 4;
        b[0] = ctr[0], b[1] = ctr[1], b[2] = ctr[2], b[3] = sqrtf(own2) * (1 + 1e-5f);
        uint32_t cell = (grid_coord(g, ctr[2], 2) * dim[1] + grid_coord(g, ctr[1], 1)) * dim[0] +
                        grid_coord(g, ctr[0], 0);
        cell_of[i] = cell;
        g->cell_start[cell + 1]++;
        float *row_reach = g->row_reach + cell / dim[0];
        *row_reach = b[3] > *row_reach ? b[3] : *row_reach;
    }
    float reach = sqrtf(reach2);
    g->reach = reach * (1 + 1e-5f);
    for (size_t c = 0; c < cells; c++)
        g->cell_start[c + 1] += g->cell_start[c];
    for (uint32_t i = 0; i < n; i++)
        g->cell_tri[g->cell_start[cell_of[i]]++] = i;
    for (size_t c = cells; c > 0; c--)
        g->cell_start[c] = g->cell_start[c - 1];
    g->cell_start[0] = 0;
    free(cell_of);
    s->grid = g;
    return true;
}

/* Squared distance from p to triangle abc (Ericson, Real-Time Collision
 * Detection, 5.1.5: the Voronoi region of the closest feature). */
static double triangle_distance2(const double p[3], const float *fa, const float *fb, const float *fc)
{
    double a[3] = {fa[0], fa[1], fa[2]}, ab[3], ac[3], ap[3], q[3];
    for (int k = 0; k < 3; k++) {
        ab[k] = (double)fb[k] - a[k];
        ac[k] = (double)fc[k] - a[k];
        ap[k] = p[k] - a[k];
    }
#define DOT3(x, y) ((x)[0] * (y)[0] + (x)[1] * (y)[1] + (x)[2] * (y)[2])
    double d1 = DOT3(ab, ap), d2 = DOT3(ac, ap);
    if (d1 <= 0 && d2 <= 0) {
        memcpy(q, a, sizeof q);
    } else {
        double bp[3] = {p[0] - fb[0], p[1] - fb[1], p[2] - fb[2]};
        double d3 = DOT3(ab, bp), d4 = DOT3(ac, bp);
        double cp[3] = {p[0] - fc[0], p[1] - fc[1], p[2] - fc[2]};
        double d5 = DOT3(ab, cp), d6 = DOT3(ac, cp);
        double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
        if (d3 >= 0 && d4 <= d3) {
            q[0] = fb[0], q[1] = fb[1], q[2] = fb[2];
        } else if (d6 >= 0 && d5 <= d6) {
            q[0] = fc[0], q[1] = fc[1], q[2] = fc[2];
        } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
            double v = d1 / (d1 - d3);
            for (int k = 0; k < 3; k++)
                q[k] = a[k] + v * ab[k];
        } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
            double w = d2 / (d2 - d6);
            for (int k = 0; k < 3; k++)
                q[k] = a[k] + w * ac[k];
        } else if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
            double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
            for (int k = 0; k < 3; k++)
                q[k] = fb[k] + w * ((double)fc[k] - fb[k]);
        } else {
            double den = va + vb + vc;
            double v = den != 0 ? vb / den : 0, w = den != 0 ? vc / den : 0;
            for (int k = 0; k < 3; k++)
                q[k] = a[k] + ab[k] * v + ac[k] * w;
        }
    }
#undef DOT3
    double d[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
    return d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
}

/* Squared distance from coordinate x to the slab of cells i along axis k,
 * widened by a thousandth of a cell and open at the grid's ends. */
static inline double slab_distance2(const source_grid *g, double x, uint32_t i, int k)
{
    double lo = g->lo[k] + ((double)i - 1e-3) * g->h, hi = g->lo[k] + ((double)i + 1 + 1e-3) * g->h;
    double d = i > 0 && x < lo ? lo - x : (i + 1 < g->dim[k] && x > hi ? x - hi : 0);
    return d * d;
}

/* One query of agrees_with_source_near: the centroid, the face's normal,
 * the sweep's running bounds, and the triangles met within a hair of the
 * nearest distance so far (the hair: `limit`, a little over `best`). */
enum { NEAR_KEEP = 32 };
typedef struct near_query {
    const float *pos;
    double p[3], nn;
    float n[3]; /* float, as the products of the normals' dot are formed */
    double best, bound, limit, slack, hair;
    int sweep;
    uint32_t kept;
    bool overflow;
    const uint32_t *near[NEAR_KEEP];
    double near_d2[NEAR_KEEP];
} near_query;

static inline void near_set_best(near_query *q, double d2)
{
    q->best = d2;
    q->limit = d2 * (1 + 1e-4) + q->hair;
    q->bound = sqrt(q->limit) + q->slack;
}

/* Whether source triangle v faces the query's way. */
static inline bool near_agrees(const near_query *q, const uint32_t v[3])
{
    const float *q0 = q->pos + (size_t)v[0] * 3, *q1 = q->pos + (size_t)v[1] * 3, *q2 = q->pos + (size_t)v[2] * 3;
    float e1[3] = {q1[0] - q0[0], q1[1] - q0[1], q1[2] - q0[2]};
    float e2[3] = {q2[0] - q0[0], q2[1] - q0[1], q2[2] - q0[2]};
    const float nf[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    double dot = q->n[0] * nf[0] + q->n[1] * nf[1] + q->n[2] * nf[2];
    double ff = (double)nf[0] * nf[0] + (double)nf[1] * nf[1] + (double)nf[2] * nf[2];
    return !(ff > 0) || dot > 1e-4 * sqrt(q->nn * ff);
}

/* One source triangle of a sweep. The first lowers the nearest distance
 * and keeps the triangles within the hair of it so far; every triangle
 * within the final hair is among them, since the hair only shrinks. The
 * second sweep, needed only when more were met than fit, asks every
 * triangle within the hair. False: one of those disagrees. */
static inline bool near_visit(near_query *q, const uint32_t v[3])
{
    const float *q0 = q->pos + (size_t)v[0] * 3, *q1 = q->pos + (size_t)v[1] * 3, *q2 = q->pos + (size_t)v[2] * 3;
    double d2 = triangle_distance2(q->p, q0, q1, q2);
    if (q->sweep == 0) {
        if (d2 < q->best)
            near_set_best(q, d2);
        if (d2 <= q->limit) {
            if (q->kept < NEAR_KEEP) {
                q->near[q->kept] = v;
                q->near_d2[q->kept++] = d2;
            } else {
                q->overflow = true;
            }
        }
        return true;
    }
    return d2 > q->limit || near_agrees(q, v);
}

/* A sweep over the grid's cells within reach. A triangle whose ball lies
 * farther than the bound (with a margin far above the rounding of either
 * distance) can neither be nearer nor within the hair, so it is passed over
 * without its exact distance. */
static bool near_sweep_grid(const source_grid *g, near_query *q)
{
    const double *p = q->p;
    double r = sqrt(q->limit) + g->reach;
    uint32_t c0[3], c1[3];
    for (int k = 0; k < 3; k++) {
        c0[k] = grid_coord(g, (float)(p[k] - r), k);
        c1[k] = grid_coord(g, (float)(p[k] + r), k);
    }
    for (uint32_t z = c0[2]; z <= c1[2]; z++)
        for (uint32_t y = c0[1]; y <= c1[1]; y++) {
            uint32_t row_id = z * g->dim[1] + y, row = row_id * g->dim[0];
            /* A row whose box (a little wider, for the rounding of the
             * binning; open outwards at the grid's sides, which take what
             * lies beyond) is farther than its largest ball plus the bound
             * holds nothing nearer. */
            double rr = g->row_reach[row_id] + q->bound;
            if (slab_distance2(g, p[1], y, 1) + slab_distance2(g, p[2], z, 2) > rr * rr)
                continue;
            for (uint32_t i = g->cell_start[row + c0[0]], e = g->cell_start[row + c1[0] + 1]; i < e; i++) {
                uint32_t t = g->cell_tri[i];
                const float *sp = g->sphere + (size_t)t * 4;
                double dx = p[0] - sp[0], dy = p[1] - sp[1], dz = p[2] - sp[2], br = sp[3] + q->bound;
                if (dx * dx + dy * dy + dz * dz > br * br)
                    continue;
                if (!near_visit(q, g->corner + (size_t)t * 3))
                    return false;
            }
        }
    return true;
}

/* Lowers the nearest distance from the cells around p, shell by shell,
 * before the first sweep sizes its box by it. That bound starts at the
 * source positions of the face's corners: a coarse face's corners stood for
 * points far from its centroid, and a box that wide takes in much of the
 * mesh. Only the bound changes, the sweep still finds the nearest triangle,
 * so the answer stays the same. */
static void near_seed_grid(const source_grid *g, near_query *q)
{
    int32_t c[3];
    for (int k = 0; k < 3; k++)
        c[k] = (int32_t)grid_coord(g, (float)q->p[k], k);
    q->sweep = 0;
    for (int32_t ring = 0; ring <= 3; ring++) {
        /* Nearer than the shell's inner side (or than a cell, to begin
         * with): what lies beyond is rarely nearer. */
        if (sqrt(q->best) <= (ring > 0 ? ring : 1) * (double)g->h)
            break;
        for (int32_t z = c[2] - ring; z <= c[2] + ring; z++) {
            for (int32_t y = c[1] - ring; y <= c[1] + ring; y++) {
                if (z < 0 || y < 0 || z >= (int32_t)g->dim[2] || y >= (int32_t)g->dim[1])
                    continue;
                bool side = z == c[2] - ring || z == c[2] + ring || y == c[1] - ring || y == c[1] + ring;
                for (int32_t x = c[0] - ring; x <= c[0] + ring; x += side ? 1 : 2 * ring) {
                    if (x < 0 || x >= (int32_t)g->dim[0])
                        continue;
                    uint32_t cell = ((uint32_t)z * g->dim[1] + (uint32_t)y) * g->dim[0] + (uint32_t)x;
                    for (uint32_t i = g->cell_start[cell]; i < g->cell_start[cell + 1]; i++)
                        near_visit(q, g->corner + (size_t)g->cell_tri[i] * 3);
                }
            }
        }
    }
}

/* The same sweep over every source triangle of a triangle mesh, without the
 * grid (cheaper for a query or two). Every point of a triangle lies within
 * the longer of its two edges at its first corner of that corner, so a
 * triangle whose first corner is farther than the bound plus the longest
 * such edge is passed over. */
static bool near_sweep_all(const lod *s, near_query *q)
{
    const uint32_t *v = s->src->indices;
    double reach = q->bound + s->longest_edge;
    for (uint32_t t = 0; t < s->src->face_count; t++, v += 3) {
        const float *a = q->pos + (size_t)v[0] * 3;
        double dx = q->p[0] - a[0], dy = q->p[1] - a[1], dz = q->p[2] - a[2];
        if (dx * dx + dy * dy + dz * dz > reach * reach)
            continue;
        if (!near_visit(q, v))
            return false;
        reach = q->bound + s->longest_edge;
    }
    return true;
}

/* Whether a face with (unnormalised) normal n and centroid c faces the same
 * way as the original surface nearest c. The source positions of `hint`
 * (the face's vertices) bound the search. Ties count against: when several
 * source triangles are (nearly) equally near, as at a crease, every one of
 * them must agree, since a comparison may pick any of them. One sweep finds
 * the nearest distance and the triangles within a hair of it (a second
 * asks them only when they were too many to keep). The answer depends
 * neither on the order the triangles are met in nor on whether the grid is
 * there. */
static bool agrees_with_source_near(const lod *s, const float n[3], const float c[3], const uint32_t hint[3])
{
    near_query q = {.pos = s->src->positions, .p = {c[0], c[1], c[2]}, .n = {n[0], n[1], n[2]}, .best = INFINITY};
    for (int j = 0; j < 3; j++) {
        const float *ph = q.pos + (size_t)hint[j] * 3;
        double d[3] = {(double)ph[0] - q.p[0], (double)ph[1] - q.p[1], (double)ph[2] - q.p[2]};
        double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        q.best = d2 < q.best ? d2 : q.best;
    }
    q.nn = (double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2];
    if (!(q.nn > 0))
        return false;
    q.slack = 1e-6 * s->diag + 1e-30;
    q.hair = 1e-14 * s->diag * s->diag;
    near_set_best(&q, q.best);
    if (s->grid) {
        near_seed_grid(s->grid, &q);
        q.kept = 0, q.overflow = false; /* the sweep meets them again */
    }
    q.sweep = 0;
    if (s->grid)
        near_sweep_grid(s->grid, &q);
    else
        near_sweep_all(s, &q);
    if (!q.overflow) {
        for (uint32_t i = 0; i < q.kept; i++)
            if (q.near_d2[i] <= q.limit && !near_agrees(&q, q.near[i]))
                return false;
        return true;
    }
    q.sweep = 1;
    return s->grid ? near_sweep_grid(s->grid, &q) : near_sweep_all(s, &q);
}

/* Tries the popped candidate; true when it collapsed. */
/* Tries a candidate; *done asks the caller to stop (error limit), *refused
 * says the collapse was invalid where it stands (topology or orientation). */
static geo_status try_collapse(lod *s, candidate c, bool *done, bool *refused)
{
    *done = false;
    *refused = false;
    uint32_t a = c.a, b = c.b;
    if (s->dead[a] || s->dead[b] || s->touched[a] > c.stamp || s->touched[b] > c.stamp)
        return GEO_OK; /* stale */
    double p[3];
    uint32_t keep;
    double cost = edge_cost(s, a, b, p, &keep);
    if (!isfinite(cost))
        return GEO_OK;
    uint32_t gone = keep == a ? b : a;
    uint32_t shared[2], shared_count;
    const float to[3] = {(float)p[0], (float)p[1], (float)p[2]};
    bool turns_ok;
    /* An interior edge joining two boundary vertices would pinch the surface. */
    if (!link_condition(s, a, b, to, !s->deep, &turns_ok, shared, &shared_count) ||
        (s->border[a] && s->border[b] && shared_count == 2)) {
        if (s->stats)
            s->stats->rejected_topology++;
        *refused = true;
        return GEO_OK;
    }
    double weight = s->q[a].w + s->q[b].w;
    double error = sqrt(cost / (weight > 1e-300 ? weight : 1e-300)); /* fmax, without the call */
    if (s->deep && turns_ok)
        turns_ok = keeps_orientation_deep(s, gone, keep, p) && keeps_orientation_deep(s, keep, gone, p);
    if (!turns_ok) {
        if (s->stats)
            s->stats->rejected_flip++;
        *refused = true;
        return GEO_OK;
    }
    if (s->max_error_abs > 0 && error > s->max_error_abs) {
        *done = true; /* signals the caller to stop */
        return GEO_OK;
    }
    if (s->stats && error > s->stats->error)
        s->stats->error = error;
    s->worst = error > s->worst ? error : s->worst;

    s->clock++;
    if (s->opt.mode == GEO_LOD_COLLAPSE && (s->uvs || s->colors || s->normals)) /* else nothing to blend */
        lerp_attributes(s, keep, gone, p);
    if (s->attr_channels) {
        if (s->opt.mode == GEO_LOD_COLLAPSE && !s->locked[keep]) {
            attribute_place(s, keep, gone, p);
        } else {
            double *qk = s->attr_q + (size_t)keep * s->attr_stride;
            const double *qg = s->attr_q + (size_t)gone * s->attr_stride;
            for (uint32_t i = 0; i < s->attr_stride; i++)
                qk[i] += qg[i];
        }
    }
    for (int k = 0; k < 3; k++)
        s->pos[(size_t)keep * 3 + k] = (float)p[k];
    quadric_sum(&s->q[keep], &s->q[keep], &s->q[gone]);
    for (int k = 0; k < 3; k++)
        s->area_normal[(size_t)keep * 3 + k] += s->area_normal[(size_t)gone * 3 + k];
    s->border[keep] |= s->border[gone];
    s->dead[gone] = 1;
    s->touched[keep] = s->clock;
    for (uint32_t i = 0; i < shared_count; i++)
        s->tri[shared[i] * 3] = NONE;
    s->live_tris -= shared_count;
    /* The removed vertex's corners, pointed at keep, go in front of keep's
     * own; the walks drop the removed triangles' corners on the way (all
     * the dead ones left, link_condition having pruned the rest). Whether
     * a collapse is valid depends on the triangles around its ends, so
     * every vertex of keep's new ring sees its refusals expire. */
    s->ring_touched[keep] = s->clock;
    uint32_t keep_list = s->first_corner[keep];
    s->first_corner[keep] = s->first_corner[gone];
    s->first_corner[gone] = NONE;
    uint32_t *end = refresh_corners(s, &s->first_corner[keep], keep, true);
    *end = keep_list;
    refresh_corners(s, end, keep, false);
    if (s->records) {
        s->records[s->record_count].removed = gone;
        s->records[s->record_count].kept = keep;
        s->record_count++;
    }
    if (s->stats)
        s->stats->collapses++;
    *done = false;
    return GEO_OK;
}

/* Whether directed edge a->b has no twin b->a in a live triangle. */
static bool is_boundary_edge(const lod *s, uint32_t a, uint32_t b)
{
    for (uint32_t c = s->first_corner[a]; c != NONE; c = s->next_corner[c]) {
        uint32_t t = c / 3;
        if (tri_dead(s, t))
            continue;
        /* a sits at corner c; the edge arriving at a comes from the previous corner. */
        uint32_t prev = s->tri[t * 3 + (c % 3 + 2) % 3];
        if (prev == b)
            return false;
    }
    return true;
}

/* ---- fold repair ------------------------------------------------------- */

static bool agrees_with_source_at(const lod *s, const double n[3], const double p[3], const float *pu,
                                  const float *pw, const uint32_t hint[3])
{
    float nf[3] = {(float)n[0], (float)n[1], (float)n[2]};
    float c[3];
    for (int k = 0; k < 3; k++)
        c[k] = ((float)p[k] + pu[k] + pw[k]) / 3;
    return agrees_with_source_near(s, nf, c, hint);
}

static void face_normal_centroid(const lod *s, uint32_t x, uint32_t y, uint32_t z, float n[3], float c[3])
{
    const float *p0 = s->pos + (size_t)x * 3, *p1 = s->pos + (size_t)y * 3, *p2 = s->pos + (size_t)z * 3;
    float e1[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
    float e2[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
    for (int k = 0; k < 3; k++)
        c[k] = (p0[k] + p1[k] + p2[k]) / 3;
}

static bool face_agrees(const lod *s, uint32_t t)
{
    const uint32_t *x = s->tri + (size_t)t * 3;
    float n[3], c[3];
    face_normal_centroid(s, x[0], x[1], x[2], n, c);
    return agrees_with_source_near(s, n, c, x);
}

/* Moves corner c from its vertex's list to v's. */
static void move_corner(lod *s, uint32_t c, uint32_t v)
{
    uint32_t *link = &s->first_corner[s->tri[c]];
    while (*link != c)
        link = &s->next_corner[*link];
    *link = s->next_corner[c];
    s->tri[c] = v;
    s->next_corner[c] = s->first_corner[v];
    s->first_corner[v] = c;
}

/* Tries to swap the diagonal of the quad around edge corner c -> next of
 * face t (the book's Figure 144 in reverse: no vertex moves, the face count
 * stays), keeping it only when both new faces agree with the source. */
static bool flip_repairs(lod *s, uint32_t t, uint32_t j)
{
    uint32_t c1w = t * 3 + (j == 2 ? 0 : j + 1);
    uint32_t u = s->tri[t * 3 + j], w = s->tri[c1w], x = s->tri[t * 3 + (j == 0 ? 2 : j - 1)];
    if (s->locked[u] && s->locked[w] && s->locked[x])
        return false;
    /* The twin face (w, u, y). */
    uint32_t c2u = NONE, y = NONE, twins = 0;
    for (uint32_t c = s->first_corner[u]; c != NONE; c = s->next_corner[c]) {
        uint32_t t2 = c / 3, k = c - t2 * 3;
        if (t2 == t || s->tri[t2 * 3] == NONE)
            continue;
        const uint32_t *z = s->tri + (size_t)t2 * 3;
        if (z[k == 0 ? 2 : k - 1] == w) {
            c2u = c;
            y = z[k == 2 ? 0 : k + 1];
            twins++;
        } else if (z[k == 2 ? 0 : k + 1] == w) {
            twins++; /* w -> u the other way round: not a simple interior edge */
        }
    }
    if (twins != 1 || y == x)
        return false;
    /* u and w each lose a face: at three they would be left with two faces
     * on the same two neighbours. */
    uint32_t faces_u = 0, faces_w = 0;
    for (uint32_t c = s->first_corner[u]; c != NONE; c = s->next_corner[c])
        faces_u += s->tri[(c / 3) * 3] != NONE;
    for (uint32_t c = s->first_corner[w]; c != NONE; c = s->next_corner[c])
        faces_w += s->tri[(c / 3) * 3] != NONE;
    if (faces_u <= 3 || faces_w <= 3 || s->border[u] || s->border[w])
        return false;
    /* The new diagonal x-y must not exist already. */
    for (uint32_t c = s->first_corner[x]; c != NONE; c = s->next_corner[c]) {
        const uint32_t *z = s->tri + (size_t)(c / 3) * 3;
        if (z[0] != NONE && (z[0] == y || z[1] == y || z[2] == y))
            return false;
    }
    /* New faces (u, y, x) and (y, w, x): both must face the way of the
     * source and of the old pair (no fold of the quad). */
    float n1[3], c1[3], n2[3], c2[3], no[3], co[3];
    face_normal_centroid(s, u, y, x, n1, c1);
    face_normal_centroid(s, y, w, x, n2, c2);
    face_normal_centroid(s, u, w, x, no, co);
    float d = n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2];
    uint32_t h1[3] = {u, y, x}, h2[3] = {y, w, x};
    if (!(d > 0) || !agrees_with_source_near(s, n1, c1, h1) || !agrees_with_source_near(s, n2, c2, h2))
        return false;
    move_corner(s, c1w, y);
    move_corner(s, c2u, x);
    for (uint32_t k = 0; k < 3; k++)
        s->corner_cost[t * 3 + k] = s->corner_cost[(c2u / 3) * 3 + k] = NAN;
    s->clock++;
    uint32_t v4[4] = {u, w, x, y};
    for (int k = 0; k < 4; k++)
        s->touched[v4[k]] = s->ring_touched[v4[k]] = s->clock;
    return true;
}

/* Last resort for a folded face whose swaps and collapses are all refused
 * (at coarse levels of a surface of higher genus most collapses fail the
 * link condition): one of its corners moves instead, no face is added or
 * removed, back towards the source position of that vertex (which lies on
 * the surface) or towards the centroid of its ring, taken only when every
 * face around the vertex then agrees with the source and none degenerates. */
static bool move_repairs(lod *s, uint32_t t)
{
    if (s->opt.mode == GEO_LOD_HALFEDGE)
        return false; /* its vertices keep their original data */
    for (uint32_t j = 0; j < 3; j++) {
        uint32_t v = s->tri[t * 3 + j];
        if (s->locked[v] || s->border[v])
            continue;
        const float *cur = s->pos + (size_t)v * 3;
        /* The centroid of v's ring (a fold over its neighbours unfolds
         * there) as the second aim. */
        float ring[3] = {0, 0, 0}, corners = 0;
        for (uint32_t c = s->first_corner[v]; c != NONE; c = s->next_corner[c]) {
            uint32_t f = c / 3, k = c - f * 3;
            if (s->tri[f * 3] == NONE)
                continue;
            const float *pu = s->pos + (size_t)s->tri[f * 3 + next_in_tri[k]] * 3;
            for (int i = 0; i < 3; i++)
                ring[i] += pu[i];
            corners++;
        }
        for (int i = 0; i < 3; i++)
            ring[i] /= corners > 0 ? corners : 1;
        for (int step = 0; step < 8; step++) {
            /* Each aim in full, then less of the way to it. */
            const float *aim = step < 4 ? s->src->positions + (size_t)v * 3 : ring;
            const float w = 1.0f - 0.25f * (float)(step % 4);
            const float q[3] = {cur[0] + w * (aim[0] - cur[0]), cur[1] + w * (aim[1] - cur[1]),
                                cur[2] + w * (aim[2] - cur[2])};
            bool fits = true;
            for (uint32_t c = s->first_corner[v]; c != NONE && fits; c = s->next_corner[c]) {
                uint32_t f = c / 3, k = c - f * 3;
                const uint32_t *x = s->tri + (size_t)f * 3;
                if (x[0] == NONE)
                    continue;
                uint32_t u = x[next_in_tri[k]], o = x[prev_in_tri[k]];
                const float *pu = s->pos + (size_t)u * 3, *po = s->pos + (size_t)o * 3;
                float e1[3] = {pu[0] - q[0], pu[1] - q[1], pu[2] - q[2]};
                float e2[3] = {po[0] - q[0], po[1] - q[1], po[2] - q[2]};
                float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                              e1[0] * e2[1] - e1[1] * e2[0]};
                float l0[3], c0[3];
                face_normal_centroid(s, v, u, o, l0, c0);
                float nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
                float ll = l0[0] * l0[0] + l0[1] * l0[1] + l0[2] * l0[2];
                float centroid[3] = {(q[0] + pu[0] + po[0]) / 3, (q[1] + pu[1] + po[1]) / 3,
                                     (q[2] + pu[2] + po[2]) / 3};
                uint32_t hint[3] = {v, u, o};
                fits = nn > 1e-12f * ll && agrees_with_source_near(s, n, centroid, hint);
            }
            if (!fits)
                continue;
            for (int k = 0; k < 3; k++)
                s->pos[(size_t)v * 3 + k] = q[k];
            s->clock++;
            s->touched[v] = s->ring_touched[v] = s->clock;
            for (uint32_t c = s->first_corner[v]; c != NONE; c = s->next_corner[c]) {
                uint32_t f = c / 3, k = c - f * 3;
                const uint32_t *x = s->tri + (size_t)f * 3;
                if (x[0] == NONE)
                    continue;
                for (int i = 0; i < 3; i++)
                    s->ring_touched[x[i]] = s->clock;
                s->corner_cost[c] = NAN;
                s->corner_cost[f * 3 + prev_in_tri[k]] = NAN;
                s->corner_cost[f * 3 + next_in_tri[k]] = NAN;
            }
            return true;
        }
    }
    return false;
}

/* Whether a face could be turned against the surface it replaces: its
 * normal is more than 60° from the original surface one of its corners
 * stands for. Faces that pass have each corner's own region facing their
 * way; the exact test is left for the few that fail. (A face that passes can
 * still disagree where its centroid lies nearer the far side of a sheet
 * thinner than its own error: one face of camel at 50% does.) */
static bool face_suspicious(const lod *s, const uint32_t x[3])
{
    float n[3], c[3];
    face_normal_centroid(s, x[0], x[1], x[2], n, c);
    float nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    for (int k = 0; k < 3; k++) {
        const float *a = s->area_normal + (size_t)x[k] * 3;
        float d = n[0] * a[0] + n[1] * a[1] + n[2] * a[2];
        float aa = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
        if (!(d > 0) || d * d < 0.25f * nn * aa)
            return true;
    }
    return false;
}

typedef struct deep_candidate {
    double cost;
    uint32_t a, b;
} deep_candidate;

static int deep_candidate_order(const void *x, const void *y)
{
    const deep_candidate *p = x, *q = y;
    if (p->cost != q->cost)
        return p->cost < q->cost ? -1 : 1;
    return p->a != q->a ? (p->a < q->a ? -1 : 1) : (p->b < q->b ? -1 : (p->b > q->b));
}

/* When every remaining collapse was refused short of the target, the
 * refusals were made by the cheap orientation proxy; the collapses are tried
 * again, cheapest first, with their new faces asked against the source
 * (only small, coarse meshes get here, so the queries are few). */
static geo_status finish_deep(lod *s, uint64_t target)
{
    if (s->max_error_abs > 0 || s->live_tris <= target)
        return GEO_OK; /* an error limit may have stopped the run */
    if (!s->grid && !prepare_deep_test(s))
        return geo_fail_oom();
    deep_candidate *list = malloc(((size_t)s->live_tris * 3 + 1) * sizeof *list);
    if (!list)
        return geo_fail_oom();
    geo_status st = GEO_OK;
    for (int round = 0; round < 16 && s->live_tris > target && !st; round++) {
        size_t n = 0;
        for (uint32_t t = 0; t < s->nt; t++) {
            if (tri_dead(s, t))
                continue;
            for (uint32_t k = 0; k < 3; k++) {
                uint32_t a = s->tri[t * 3 + k], b = s->tri[t * 3 + (k == 2 ? 0 : k + 1)];
                if (a > b && !is_boundary_edge(s, a, b))
                    continue; /* interior edges once */
                double p[3];
                uint32_t keep;
                double cost = edge_cost(s, a, b, p, &keep);
                if (isfinite(cost))
                    list[n++] = (deep_candidate){cost, a, b};
            }
        }
        qsort(list, n, sizeof *list, deep_candidate_order);
        uint64_t before = s->live_tris;
        for (size_t i = 0; i < n && s->live_tris > target && !st; i++) {
            if (s->dead[list[i].a] || s->dead[list[i].b])
                continue;
            candidate c = {0, list[i].a, list[i].b, s->clock};
            bool stop, refused;
            s->deep = true;
            st = try_collapse(s, c, &stop, &refused);
            s->deep = false;
        }
        if (s->live_tris == before)
            break;
    }
    free(list);
    return st;
}

/* One collapse made to repair a fold: no worse than what the target already
 * cost (unless the target is still ahead), with the new faces checked
 * against the source. *ok says whether it collapsed. */
static geo_status repair_collapse(lod *s, uint32_t a, uint32_t b, uint64_t target, bool *ok)
{
    candidate c = {0, a, b, s->clock};
    bool stop, refused;
    uint64_t before = s->live_tris;
    double limit = s->max_error_abs;
    if (s->live_tris <= target || limit == 0)
        s->max_error_abs = s->live_tris <= target ? s->worst : 0;
    s->deep = true;
    geo_status st = try_collapse(s, c, &stop, &refused);
    s->deep = false;
    s->max_error_abs = limit;
    *ok = s->live_tris < before;
    return st;
}

static bool triangle_source(const lod *s)
{
    return geo_mesh_triangle_count(s->src) == s->src->face_count;
}

/* For near_sweep_all: how far a source triangle reaches from its first
 * corner, at most (the longer of the two edges there); false when there is
 * nothing to go by. */
static bool measure_longest_edge(lod *s)
{
    const geo_mesh *m = s->src;
    float longest2 = 0;
    for (uint32_t t = 0; t < m->face_count; t++) {
        const uint32_t *v = m->indices + (size_t)t * 3;
        const float *a = m->positions + (size_t)v[0] * 3, *b = m->positions + (size_t)v[1] * 3,
                    *c = m->positions + (size_t)v[2] * 3;
        float e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, f[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        float ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2], ff = f[0] * f[0] + f[1] * f[1] + f[2] * f[2];
        float l2 = ee > ff ? ee : ff;
        longest2 = l2 > longest2 ? l2 : longest2;
    }
    /* Widened far past the rounding of the distances it bounds. */
    s->longest_edge = sqrt((double)longest2) * (1 + 1e-5) + 1e-6 * s->diag;
    return s->longest_edge > 0 && isfinite(s->longest_edge);
}

/* Final check of the result: faces that turned against the source are
 * repaired by swapping one of their edges, or collapsing one away, where
 * that helps. Progressive meshes are left alone (their records know only
 * collapses). Coarse results (at most 1/32 of the input, where big faces
 * fold over thin parts) have every face tested against the source; finer
 * ones only the faces that face_suspicious picks, so the source grid is
 * built only when some face needs it. */
static geo_status repair_folds(lod *s, uint64_t target)
{
    if (s->records || s->live_tris == 0)
        return GEO_OK;
    geo_status st = finish_deep(s, target);
    if (st)
        return st;
    bool every = target * 32 <= s->nt;
    uint32_t *bad = NULL, bad_count = 0;
    for (uint32_t t = 0; t < s->nt; t++) {
        if (s->tri[t * 3] == NONE || (!every && !face_suspicious(s, s->tri + (size_t)t * 3)))
            continue;
        if (!bad && !(bad = malloc(((size_t)s->live_tris + 1) * sizeof *bad)))
            return geo_fail_oom();
        bad[bad_count++] = t;
    }
    if (bad_count == 0)
        return GEO_OK;
    /* Every candidate is queried once; later rounds revisit the ones left
     * (a repair checks the faces it makes itself). A query or two on a
     * triangle mesh costs less without the grid than building it. */
    if (!s->grid && (bad_count > 2 || !triangle_source(s) || !measure_longest_edge(s)) && !prepare_deep_test(s)) {
        free(bad);
        return geo_fail_oom();
    }
    uint32_t kept = 0;
    for (uint32_t i = 0; i < bad_count; i++)
        if (!face_agrees(s, bad[i]))
            bad[kept++] = bad[i];
    bad_count = kept;
    if (bad_count && !s->grid && !prepare_deep_test(s)) {
        free(bad);
        return geo_fail_oom();
    }
    for (int round = 0; round < 4 && bad_count; round++) {
        uint32_t repaired = 0, left = 0, clock = s->clock;
        for (uint32_t i = 0; i < bad_count; i++) {
            uint32_t t = bad[i];
            if (s->tri[t * 3] == NONE || (round > 0 && face_agrees(s, t)))
                continue;
            bool ok = false;
            for (uint32_t j = 0; j < 3 && !ok; j++)
                ok = flip_repairs(s, t, j);
            /* Otherwise collapse one of its edges away (two faces under
             * the target), or failing that one of the edges around its
             * corners, the new faces checked against the source too. */
            for (uint32_t j = 0; j < 3 && !ok && s->tri[t * 3] != NONE; j++) {
                const uint32_t *x = s->tri + (size_t)t * 3;
                geo_status st = repair_collapse(s, x[j], x[j == 2 ? 0 : j + 1], target, &ok);
                if (st) {
                    free(bad);
                    return st;
                }
            }
            uint32_t corners[3] = {s->tri[t * 3], s->tri[t * 3 + 1], s->tri[t * 3 + 2]};
            for (uint32_t j = 0; j < 3 && !ok && s->tri[t * 3] != NONE; j++) {
                for (uint32_t c = s->first_corner[corners[j]]; c != NONE && !ok; c = s->next_corner[c]) {
                    const uint32_t *y = s->tri + (size_t)(c / 3) * 3;
                    if (y[0] == NONE || c / 3 == t)
                        continue;
                    uint32_t k = c % 3;
                    geo_status st = repair_collapse(s, y[k], y[k == 2 ? 0 : k + 1], target, &ok);
                    if (st) {
                        free(bad);
                        return st;
                    }
                }
            }
            /* A collapse around the face may leave it as it was. */
            ok = ok && (s->tri[t * 3] == NONE || face_agrees(s, t));
            if (!ok && s->tri[t * 3] != NONE)
                ok = move_repairs(s, t);
            repaired += ok;
            if (!ok && s->tri[t * 3] != NONE)
                bad[left++] = t;
        }
        bad_count = left;
        if (s->stats)
            s->stats->repaired_folds += repaired;
        if (s->clock == clock)
            break; /* nothing changed: the next round would do the same */
    }
    free(bad);
    return GEO_OK;
}



/* Orders ids [0, n) by their non-negative float costs (given as bits):
 * two 11-bit counting passes over the top 22 bits (exponent and 14 bits of
 * mantissa, ties in id order). Finer differences than 1 part in 16384 do not
 * matter to a pass that takes everything up to 1.5 x its goal's cost. */
static void sort_by_cost(const uint32_t *bits, uint32_t n, uint32_t *order, uint32_t *tmp)
{
    uint32_t lo[2049] = {0}, hi[2049] = {0};
    for (uint32_t i = 0; i < n; i++) {
        lo[((bits[i] >> 9) & 2047) + 1]++;
        hi[((bits[i] >> 20) & 2047) + 1]++;
    }
    for (int i = 0; i < 2048; i++) {
        lo[i + 1] += lo[i];
        hi[i + 1] += hi[i];
    }
    for (uint32_t i = 0; i < n; i++)
        tmp[lo[(bits[i] >> 9) & 2047]++] = i;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t id = tmp[i];
        order[hi[(bits[id] >> 20) & 2047]++] = id;
    }
}

/* Collapses until the triangle count reaches `target` (or the error limit),
 * in passes (as meshoptimizer does): each pass costs every edge, sorts them,
 * and collapses them cheapest first while neither end has moved in this
 * pass. Greedy within a pass, sequential in memory, no heap to maintain. */
static geo_status run_until(lod *s, uint64_t target, bool *exhausted)
{
    *exhausted = false;
    uint32_t *corners = NULL, *bits = NULL, *order = NULL, *scratch = NULL, *live = NULL;
    size_t cap = 0, list_cap = 0;
    bool rescue = false;
    geo_status st = GEO_OK;
    /* Live triangles, compacted as each pass walks them. */
    uint32_t live_count = 0;
    live = malloc(((size_t)s->nt + 1) * sizeof *live);
    if (!live)
        return geo_fail_oom();
    for (uint32_t t = 0; t < s->nt; t++)
        if (!tri_dead(s, t))
            live[live_count++] = t;
    /* Closed surfaces skip the boundary-edge test of every triangle. */
    bool any_border = s->nv > 0 && memchr(s->border, 1, s->nv) != NULL;
#if defined(LOD_HAVE_AVX_COSTS)
    bool avx = __builtin_cpu_supports("avx");
#else
    bool avx = false;
#endif
    while (s->live_tris > target && !st) {
        size_t need = (size_t)s->live_tris * 3;
        if (need > cap) {
            free(corners);
            cap = need;
            if (!(corners = malloc(cap * sizeof *corners))) {
                st = geo_fail_oom();
                break;
            }
        }
        /* Every live edge once, named by the corner it leaves: a manifold
         * interior edge is met once in each direction, so take it where
         * a < b; a boundary edge only has one direction, so take it there
         * whichever way it runs. Its cost is reused while neither end has
         * changed since it was computed; an edge refused before is skipped
         * until something around it changes. */
        /* First the corners that name an edge, gathered without branching
         * on a < b (a coin toss for the branch predictor), then their costs. */
        uint32_t named = 0, kept = 0;
        for (uint32_t i = 0; i < live_count; i++) {
            uint32_t t = live[i];
            const uint32_t *x = s->tri + (size_t)t * 3;
            if (x[0] == NONE)
                continue;
            live[kept++] = t;
            uint32_t x0 = x[0], x1 = x[1], x2 = x[2];
            corners[named] = t * 3;
            named += x0 < x1;
            corners[named] = t * 3 + 1;
            named += x1 < x2;
            corners[named] = t * 3 + 2;
            named += x2 < x0;
            /* A boundary edge only has one direction: take it whichever way it runs. */
            if (any_border && (s->border[x0] & s->border[x1] & (x0 > x1)) | (s->border[x1] & s->border[x2] & (x1 > x2)) |
                (s->border[x2] & s->border[x0] & (x2 > x0))) {
                for (uint32_t k = 0; k < 3; k++) {
                    uint32_t a = x[k], b = x[next_in_tri[k]];
                    if (a > b && s->border[a] && s->border[b] && is_boundary_edge(s, a, b))
                        corners[named++] = t * 3 + k;
                }
            }
        }
        /* The edges' lists, sized for the edges named (about half the
         * corners) rather than every corner. */
        if (named > list_cap) {
            free(bits), free(order), free(scratch);
            list_cap = named;
            bits = malloc(list_cap * sizeof *bits);
            order = malloc(list_cap * sizeof *order);
            scratch = malloc(list_cap * sizeof *scratch);
            if (!bits || !order || !scratch) {
                st = geo_fail_oom();
                break;
            }
        }
        /* Drop the refused edges and list those without a cost, cost those
         * in a batch, then keep the finite. (The list's corners and ends go
         * in `order`, `scratch` and `bits`, free until the sort.) */
        uint32_t open = 0, uncosted = 0;
        uint32_t *uncosted_corner = order, *uncosted_a = scratch, *uncosted_b = bits;
        for (uint32_t i = 0; i < named; i++) {
            uint32_t corner = corners[i], a, b;
            corner_ends(s, corner, &a, &b);
            uint32_t refused = s->corner_refused[corner];
            if (refused != NONE && refused >= s->ring_touched[a] && refused >= s->ring_touched[b])
                continue;
            corners[open++] = corner;
            float f = s->corner_cost[corner];
            if (f != f) {
                uncosted_corner[uncosted] = corner;
                uncosted_a[uncosted] = a;
                uncosted_b[uncosted++] = b;
            }
        }
        cost_corners(s, uncosted_corner, uncosted_a, uncosted_b, uncosted, avx);
        uint32_t m = 0;
        for (uint32_t i = 0; i < open; i++) {
            uint32_t corner = corners[i];
            float f = s->corner_cost[corner];
            if (!isfinite(f))
                continue;
            memcpy(&bits[m], &f, sizeof f); /* non-negative floats sort like their bits */
            corners[m++] = corner;
        }
        live_count = kept;
        if (m == 0) {
            *exhausted = true;
            break;
        }
        sort_by_cost(bits, m, order, scratch);
        /* The pass aims at the whole excess (each collapse removes about two
         * triangles), but only takes collapses up to 1.5 x the cost of the
         * one at its goal: many cheap candidates are refused (shared
         * vertices, flips), and those far past the goal must wait for a pass
         * that has seen the new costs. When every candidate under the limit
         * is refused, a rescue pass takes a few of the cheapest that are
         * allowed, whatever their cost. */
        uint64_t excess = s->live_tris - target;
        uint64_t goal = excess / 2 + 1;
        float goal_cost;
        memcpy(&goal_cost, &bits[order[goal < m ? goal : m - 1]], sizeof goal_cost);
        float limit = rescue || goal >= m ? INFINITY : 1.5f * goal_cost;
        uint64_t allowed = rescue ? goal / 16 + 1 : goal;
        uint32_t stamp = s->clock, done_here = 0;
        for (uint32_t i = 0; i < m && s->live_tris > target && done_here < allowed; i++) {
            /* The candidates come in cost order, scattered over the mesh:
             * fetch a later one's triangle, and a nearer one's vertex
             * data, while this one is tried. */
            if (i + 16 < m)
                prefetch(s->tri + corners[order[i + 16]] / 3 * 3);
            if (i + 8 < m) {
                uint32_t ahead = corners[order[i + 8]];
                const uint32_t *y = s->tri + ahead / 3 * 3;
                uint32_t ya = y[ahead % 3], yb = y[next_in_tri[ahead % 3]];
                if (ya != NONE && yb != NONE) {
                    prefetch(&s->q[ya]), prefetch(&s->q[yb]);
                    prefetch(&s->first_corner[ya]), prefetch(&s->first_corner[yb]);
                    prefetch(s->pos + (size_t)ya * 3), prefetch(s->pos + (size_t)yb * 3);
                }
            }
            uint32_t id = order[i];
            float f;
            memcpy(&f, &bits[id], sizeof f);
            if (f > limit)
                break;
            uint32_t corner = corners[id];
            if (tri_dead(s, corner / 3))
                continue; /* removed by an earlier collapse of this pass */
            const uint32_t *x = s->tri + (size_t)(corner / 3) * 3;
            candidate c = {f, x[corner % 3], x[next_in_tri[corner % 3]], stamp};
            /* try_collapse's own first test, here so the common stale
             * candidate costs no call. */
            if (s->touched[c.a] > stamp || s->touched[c.b] > stamp)
                continue;
            bool stop, refused;
            uint64_t tris = s->live_tris;
            st = try_collapse(s, c, &stop, &refused);
            if (st)
                break;
            if (refused)
                s->corner_refused[corner] = s->clock;
            if (stop) {
                *exhausted = true;
                break;
            }
            done_here += s->live_tris < tris;
        }
        if (*exhausted)
            break;
        if (done_here == 0 && rescue) {
            *exhausted = true;
            break;
        }
        rescue = done_here == 0;
    }
    free(corners);
    free(bits);
    free(order);
    free(scratch);
    free(live);
    if (!st)
        st = repair_folds(s, target);
    return st;
}

enum { SNAPSHOT_RUN = 1024 };

static geo_status add_run(geo_mesh *r, const uint32_t *tri, const uint32_t *material, uint32_t count)
{
    uint32_t first = r->face_count;
    geo_status st = geo_mesh_add_faces(r, tri, count, 3);
    for (uint32_t i = 0; i < count && !st && r->face_materials; i++)
        r->face_materials[first + i] = material[i];
    return st;
}

/* The current state as a compact mesh: live triangles in their original
 * order (so groups stay contiguous), referenced vertices in theirs. */
static geo_status snapshot(const lod *s, geo_mesh **out)
{
    const geo_mesh *m = s->src;
    geo_mesh *r;
    geo_status st = geo_mesh_create(m->allocator, &r);
    if (st)
        return st;
    uint32_t *remap = malloc(((size_t)s->nv + 1) * sizeof *remap);
    if (!remap) {
        geo_mesh_destroy(r);
        return geo_fail_oom();
    }
    for (uint32_t v = 0; v < s->nv; v++)
        remap[v] = NONE;
    uint32_t nv = 0;
    for (uint32_t t = 0; t < s->nt; t++)
        if (!tri_dead(s, t))
            for (int k = 0; k < 3; k++)
                if (remap[s->tri[t * 3 + k]] == NONE)
                    remap[s->tri[t * 3 + k]] = 0;
    for (uint32_t v = 0; v < s->nv; v++)
        if (remap[v] != NONE)
            remap[v] = nv++;
    unsigned attrs = (s->normals ? GEO_ATTR_NORMAL : 0u) | (s->uvs ? GEO_ATTR_UV : 0u) | (s->colors ? GEO_ATTR_COLOR : 0u);
    st = geo_mesh_enable_attributes(r, attrs);
    if (!st)
        st = geo_mesh_reserve(r, nv, (uint32_t)s->live_tris, (uint32_t)s->live_tris * 3);
    if (!st)
        st = geo_mesh_add_vertices(r, nv, NULL);
    if (!st && m->vertex_origin) {
        r->vertex_origin = malloc((size_t)r->vertex_capacity * sizeof *r->vertex_origin);
        if (!r->vertex_origin)
            st = geo_fail_oom();
    }
    for (uint32_t v = 0; v < s->nv && !st; v++) {
        uint32_t n = remap[v];
        if (n == NONE)
            continue;
        memcpy(r->positions + (size_t)n * 3, s->pos + (size_t)v * 3, 12);
        if (s->normals)
            memcpy(r->normals + (size_t)n * 3, s->normals + (size_t)v * 3, 12);
        if (s->uvs)
            memcpy(r->uvs + (size_t)n * 2, s->uvs + (size_t)v * 2, 8);
        if (s->colors)
            memcpy(r->colors + (size_t)n * 4, s->colors + (size_t)v * 4, 16);
        if (r->vertex_origin)
            r->vertex_origin[n] = m->vertex_origin[v];
    }
    for (uint32_t i = 0; i < m->material_count && !st; i++)
        st = geo_mesh_add_material(r, &m->materials[i], NULL);
    if (!st && m->face_materials) {
        r->face_materials = malloc((size_t)r->face_capacity * sizeof *r->face_materials);
        if (!r->face_materials)
            st = geo_fail_oom();
    }
    /* The triangles in runs (ending at group starts), each added at once. */
    uint32_t run[SNAPSHOT_RUN * 3], run_material[SNAPSHOT_RUN], run_count = 0, group = 0;
    for (uint32_t t = 0; t < s->nt && !st; t++) {
        if (tri_dead(s, t))
            continue;
        uint32_t f = s->tri_face ? s->tri_face[t] : 0;
        bool opens = group < m->group_count && m->groups[group].first_face <= f;
        if (opens || run_count == SNAPSHOT_RUN) {
            st = add_run(r, run, run_material, run_count);
            run_count = 0;
        }
        /* Open the groups whose range starts at or before this face. */
        while (!st && group < m->group_count && m->groups[group].first_face <= f)
            st = geo_mesh_begin_group(r, m->groups[group++].name);
        for (int k = 0; k < 3; k++)
            run[run_count * 3 + k] = remap[s->tri[t * 3 + k]];
        run_material[run_count++] = m->face_materials ? m->face_materials[f] : 0;
    }
    if (!st)
        st = add_run(r, run, run_material, run_count);
    if (!st && m->material_library) {
        size_t n = strlen(m->material_library) + 1;
        r->material_library = malloc(n);
        if (r->material_library)
            memcpy(r->material_library, m->material_library, n);
    }
    free(remap);
    if (st) {
        geo_mesh_destroy(r);
        return st;
    }
    *out = r;
    return GEO_OK;
}

static uint64_t target_of(const lod *s, double ratio)
{
    uint64_t t = 0;
    if (s->opt.target_triangles)
        t = s->opt.target_triangles;
    if (ratio > 0) {
        uint64_t r = (uint64_t)llround(ratio * (double)s->nt);
        t = t > r ? t : r;
    }
    return t;
}

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void finish_stats(const lod *s, const geo_mesh *r, geo_lod_stats *stats, double t0)
{
    if (!stats)
        return;
    stats->triangles_out = r->face_count;
    stats->vertices_out = r->vertex_count;
    stats->error_relative = s->diag > 0 ? stats->error / s->diag : 0;
    stats->seconds = now_seconds() - t0;
}

geo_status geo_lod_simplify_levels(const geo_mesh *mesh, const geo_lod_options *options, const double *ratios,
                                   uint32_t count, geo_mesh **out, geo_lod_stats *stats)
{
    double t0 = now_seconds();
    for (uint32_t i = 0; i < count; i++) {
        out[i] = NULL;
        if (!(ratios[i] > 0 && ratios[i] <= 1) || (i > 0 && ratios[i] > ratios[i - 1]))
            return geo_fail(GEO_ERR_INVALID_ARGUMENT,
                            "simplify: level ratios must lie in (0, 1] and decrease (got %g)", ratios[i]);
    }
    lod s;
    geo_lod_stats running;
    geo_status st = lod_init(&s, mesh, options, &running);
    s.max_error_abs = s.opt.max_error * s.diag;
    bool exhausted = false;
    for (uint32_t i = 0; i < count && !st; i++) {
        if (!exhausted)
            st = run_until(&s, target_of(&s, ratios[i]), &exhausted);
        if (!st)
            st = snapshot(&s, &out[i]);
        if (!st && stats) {
            stats[i] = running;
            stats[i].triangles_target = target_of(&s, ratios[i]);
            finish_stats(&s, out[i], &stats[i], t0);
        }
    }
    lod_free(&s);
    if (st)
        for (uint32_t i = 0; i < count; i++) {
            geo_mesh_destroy(out[i]);
            out[i] = NULL;
        }
    return st;
}

geo_status geo_lod_simplify(geo_mesh *mesh, const geo_lod_options *options, geo_lod_stats *stats)
{
    geo_lod_options o = options ? *options : geo_lod_options_default();
    double ratio = o.target_ratio;
    if (ratio == 0 && o.target_triangles == 0 && o.max_error == 0)
        ratio = 0.5;
    if (ratio == 0)
        ratio = 1e-300; /* the other criteria decide; a ratio of ~0 never binds */
    o.target_ratio = ratio; /* set-up weighs the planes by the target */
    geo_mesh *r;
    geo_status st = geo_lod_simplify_levels(mesh, &o, &ratio, 1, &r, stats);
    if (st)
        return st;
    /* Swap contents so the caller's pointer now holds the result. */
    geo_mesh tmp = *mesh;
    *mesh = *r;
    *r = tmp;
    geo_mesh_destroy(r);
    return GEO_OK;
}

/* ---- progressive meshes ------------------------------------------------ */

geo_status geo_lod_progressive(const geo_mesh *mesh, const geo_lod_options *options, geo_progressive_mesh **out,
                               geo_lod_stats *stats)
{
    double t0 = now_seconds();
    *out = NULL;
    geo_lod_options o = options ? *options : geo_lod_options_default();
    o.mode = GEO_LOD_HALFEDGE; /* vertices must keep their data across levels */
    lod s;
    geo_lod_stats running;
    geo_status st = lod_init(&s, mesh, &o, &running);
    geo_progressive_mesh *pm = NULL;
    uint32_t *order = NULL, *rank = NULL, *level = NULL, *tri_order = NULL;
    if (!st) {
        s.records = malloc(((size_t)s.nv + 1) * sizeof *s.records);
        if (!s.records)
            st = geo_fail_oom();
    }
    bool exhausted;
    s.max_error_abs = s.opt.max_error * s.diag;
    double ratio = o.target_ratio;
    if (!st)
        st = run_until(&s, ratio > 0 || o.target_triangles ? target_of(&s, ratio) : 0, &exhausted);
    if (st) {
        lod_free(&s);
        return st;
    }
    /* Vertex order: survivors first (in index order), then removed vertices,
     * last removed first, so every collapse target precedes its source. */
    uint32_t nv = s.nv;
    order = malloc(((size_t)nv + 1) * sizeof *order);
    rank = malloc(((size_t)nv + 1) * sizeof *rank);
    level = malloc(((size_t)s.nt + 1) * sizeof *level);
    tri_order = malloc(((size_t)s.nt + 1) * sizeof *tri_order);
    pm = calloc(1, sizeof *pm);
    if (!order || !rank || !level || !tri_order || !pm) {
        st = geo_fail_oom();
        goto done;
    }
    uint32_t n = 0;
    for (uint32_t v = 0; v < nv; v++)
        if (!s.dead[v])
            order[n++] = v;
    pm->base_vertices = n;
    for (uint32_t r = s.record_count; r-- > 0;)
        order[n++] = s.records[r].removed;
    for (uint32_t i = 0; i < nv; i++)
        rank[order[i]] = i;
    pm->collapse_to = malloc(((size_t)nv + 1) * sizeof *pm->collapse_to);
    pm->face_level = malloc(((size_t)s.nt + 1) * sizeof *pm->face_level);
    if (!pm->collapse_to || !pm->face_level) {
        st = geo_fail_oom();
        goto done;
    }
    for (uint32_t i = 0; i < nv; i++)
        pm->collapse_to[i] = i;
    for (uint32_t r = 0; r < s.record_count; r++)
        pm->collapse_to[rank[s.records[r].removed]] = rank[s.records[r].kept];
    /* A triangle vanishes with the first of its vertices whose collapse lands
     * on another of its vertices; replaying the collapses finds it. Replay
     * on the source triangles: level = rank of the removed vertex. */
    {
        const geo_mesh *m = mesh;
        uint32_t t = 0;
        for (uint32_t f = 0; f < m->face_count; f++) {
            const uint32_t *c = geo_mesh_face(m, f);
            for (uint32_t i = 1; i + 1 < geo_mesh_face_size(m, f); i++) {
                uint32_t x[3] = {c[0], c[i], c[i + 1]};
                if (x[0] == x[1] || x[1] == x[2] || x[0] == x[2])
                    continue;
                uint32_t r3[3] = {rank[x[0]], rank[x[1]], rank[x[2]]};
                /* Walk the levels down: at each step the highest-ranked
                 * vertex is the next to collapse. */
                for (;;) {
                    int hi = r3[0] > r3[1] ? (r3[0] > r3[2] ? 0 : 2) : (r3[1] > r3[2] ? 1 : 2);
                    if (r3[hi] < pm->base_vertices) {
                        level[t] = 0;
                        break;
                    }
                    uint32_t to = pm->collapse_to[r3[hi]];
                    if (to == r3[(hi + 1) % 3] || to == r3[(hi + 2) % 3]) {
                        level[t] = r3[hi];
                        break;
                    }
                    r3[hi] = to;
                }
                tri_order[t] = t;
                t++;
            }
        }
    }
    /* Triangles by level, ascending (counting sort over vertex ranks). */
    {
        uint32_t *count = calloc((size_t)nv + 2, sizeof *count);
        if (!count) {
            st = geo_fail_oom();
            goto done;
        }
        for (uint32_t t = 0; t < s.nt; t++)
            count[level[t] + 1]++;
        for (uint32_t i = 0; i <= nv; i++)
            count[i + 1] += count[i];
        for (uint32_t t = 0; t < s.nt; t++)
            tri_order[count[level[t]]++] = t;
        free(count);
    }
    st = geo_mesh_create(mesh->allocator, &pm->mesh);
    unsigned attrs = geo_mesh_attributes(mesh);
    if (!st)
        st = geo_mesh_enable_attributes(pm->mesh, attrs);
    if (!st)
        st = geo_mesh_reserve(pm->mesh, nv, s.nt, s.nt * 3);
    if (!st)
        st = geo_mesh_add_vertices(pm->mesh, nv, NULL);
    for (uint32_t i = 0; i < nv && !st; i++) {
        uint32_t v = order[i];
        memcpy(pm->mesh->positions + (size_t)i * 3, mesh->positions + (size_t)v * 3, 12);
        if (mesh->normals)
            memcpy(pm->mesh->normals + (size_t)i * 3, mesh->normals + (size_t)v * 3, 12);
        if (mesh->uvs)
            memcpy(pm->mesh->uvs + (size_t)i * 2, mesh->uvs + (size_t)v * 2, 8);
        if (mesh->colors)
            memcpy(pm->mesh->colors + (size_t)i * 4, mesh->colors + (size_t)v * 4, 16);
    }
    if (!st) {
        /* The source triangles (in set-up order, ranked indices), reordered by level. */
        uint32_t *src_tri = malloc(((size_t)s.nt * 3 + 1) * sizeof *src_tri);
        if (!src_tri) {
            st = geo_fail_oom();
            goto done;
        }
        uint32_t t = 0;
        for (uint32_t f = 0; f < mesh->face_count; f++) {
            const uint32_t *c = geo_mesh_face(mesh, f);
            for (uint32_t i = 1; i + 1 < geo_mesh_face_size(mesh, f); i++) {
                if (c[0] == c[i] || c[i] == c[i + 1] || c[0] == c[i + 1])
                    continue;
                src_tri[t * 3] = rank[c[0]], src_tri[t * 3 + 1] = rank[c[i]], src_tri[t * 3 + 2] = rank[c[i + 1]];
                t++;
            }
        }
        for (uint32_t i = 0; i < s.nt && !st; i++) {
            uint32_t tt = tri_order[i];
            st = geo_mesh_add_face(pm->mesh, src_tri + (size_t)tt * 3, 3);
            pm->face_level[i] = level[tt];
        }
        free(src_tri);
    }
    if (!st && stats) {
        *stats = running;
        stats->triangles_out = geo_progressive_triangle_count(pm, pm->base_vertices);
        stats->vertices_out = pm->base_vertices;
        stats->error_relative = s.diag > 0 ? stats->error / s.diag : 0;
        stats->seconds = now_seconds() - t0;
    }
done:
    free(order);
    free(rank);
    free(level);
    free(tri_order);
    lod_free(&s);
    if (st) {
        geo_progressive_destroy(pm);
        return st;
    }
    *out = pm;
    return GEO_OK;
}

uint32_t geo_progressive_triangle_count(const geo_progressive_mesh *pm, uint32_t vertex_count)
{
    /* face_level is ascending: count the levels below vertex_count. */
    uint32_t lo = 0, hi = pm->mesh->face_count;
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (pm->face_level[mid] < vertex_count)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

geo_status geo_progressive_extract(const geo_progressive_mesh *pm, uint32_t vertex_count, geo_mesh **out)
{
    const geo_mesh *m = pm->mesh;
    if (vertex_count < pm->base_vertices || vertex_count > m->vertex_count)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "progressive mesh: level %u outside [%u, %u]", vertex_count,
                        pm->base_vertices, m->vertex_count);
    geo_mesh *r;
    geo_status st = geo_mesh_create(m->allocator, &r);
    if (!st)
        st = geo_mesh_enable_attributes(r, geo_mesh_attributes(m));
    if (!st)
        st = geo_mesh_add_vertices(r, vertex_count, NULL);
    if (st) {
        geo_mesh_destroy(r);
        return st;
    }
    memcpy(r->positions, m->positions, (size_t)vertex_count * 12);
    if (m->normals)
        memcpy(r->normals, m->normals, (size_t)vertex_count * 12);
    if (m->uvs)
        memcpy(r->uvs, m->uvs, (size_t)vertex_count * 8);
    if (m->colors)
        memcpy(r->colors, m->colors, (size_t)vertex_count * 16);
    uint32_t nt = geo_progressive_triangle_count(pm, vertex_count);
    for (uint32_t t = 0; t < nt && !st; t++) {
        uint32_t tri[3];
        for (int k = 0; k < 3; k++) {
            uint32_t v = m->indices[t * 3 + k];
            while (v >= vertex_count)
                v = pm->collapse_to[v];
            tri[k] = v;
        }
        st = geo_mesh_add_face(r, tri, 3);
    }
    if (st) {
        geo_mesh_destroy(r);
        return st;
    }
    *out = r;
    return GEO_OK;
}

geo_status geo_progressive_write(const geo_progressive_mesh *pm, const char *path)
{
    geo_output out;
    geo_status st = geo_output_open(&out, path);
    if (st)
        return st;
    const geo_mesh *m = pm->mesh;
    fprintf(out.file, "geopm 1\nvertices %u base %u triangles %u\n", m->vertex_count, pm->base_vertices,
            m->face_count);
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        char x[3][GEO_FLOAT_TEXT_MAX];
        for (int k = 0; k < 3; k++)
            geo_format_float(x[k], m->positions[v * 3 + k]);
        fprintf(out.file, "v %s %s %s %u\n", x[0], x[1], x[2], pm->collapse_to[v]);
    }
    for (uint32_t t = 0; t < m->face_count; t++)
        fprintf(out.file, "f %u %u %u %u\n", m->indices[t * 3], m->indices[t * 3 + 1], m->indices[t * 3 + 2],
                pm->face_level[t]);
    return geo_output_commit(&out);
}

void geo_progressive_destroy(geo_progressive_mesh *pm)
{
    if (!pm)
        return;
    geo_mesh_destroy(pm->mesh);
    free(pm->collapse_to);
    free(pm->face_level);
    free(pm);
}
