/* Whether a collapse keeps the surface a surface and its faces facing their
 * way (book §13.8): the link condition (Dey et al.), the flip test of every
 * surviving triangle, and the deep test of the new faces against the source.
 * Inline, for the one collapse in loop.c that asks them of every candidate:
 * the compiler specialises them into it. */
#ifndef GEO_LOD_TOPOLOGY_H
#define GEO_LOD_TOPOLOGY_H

#include "lod/lod_state.h"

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
    return dot > 0 && !(l1 <= LOD_DEGENERATE_AREA2 * l0);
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
    __m128 tiny = _mm_mul_ps(_mm_shuffle_ps(d, d, _MM_SHUFFLE(1, 1, 1, 1)), _mm_set1_ps(LOD_DEGENERATE_AREA2));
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
static inline bool keeps_orientation_deep(const lod *s, uint32_t v, uint32_t other, const double p[3])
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
        if (!geo_lod_agrees_with_source_at(s, n1, p, pu, pw, hint))
            return false;
    }
    return true;
}

/* Whether a has a live triangle over the two vertices of x other than b
 * (x being one of b's triangles). */
static inline bool has_triangle_over(const lod *s, uint32_t a, uint32_t b, const uint32_t *x)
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
static inline bool link_condition(lod *s, uint32_t a, uint32_t b, const float to[3], bool test_turns,
                                  bool *turns_ok, uint32_t *shared, uint32_t *shared_count)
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
        for (int k = 0; k < 2; k++) {
            /* Neighbours are told apart by position where vertices share one:
             * two wedges of one position are the same neighbour once welded. */
            uint32_t key = s->remap ? s->remap[ends[k]] : ends[k];
            if (ends[k] != a && ends[k] != b && s->mark[key] != tag_apex)
                s->mark[key] = has_b ? tag_apex : tag_a;
        }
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
            uint32_t key = s->remap ? s->remap[ends[k]] : ends[k];
            if (s->mark[key] == tag_a)
                return false; /* a common neighbour that is no apex */
            apexes += s->mark[key] == tag_apex;
        }
        if (apexes == 2 && has_triangle_over(s, a, b, x))
            return false; /* b's triangle over both apexes would double a's */
        if (test_turns && !flipped)
            flipped = !turn_keeps_orientation(s, &m, ends[0], ends[1]);
    }
    *turns_ok = !flipped;
    return *shared_count > 0;
}

/* The link condition in position space, for collapses next to vertices that
 * share their position: the common neighbours of a's and b's positions (over
 * every wedge, through remap) must be the apexes of the faces on the edge.
 * Otherwise two wedges would each get a face on one welded edge, which the
 * index-space test cannot see (slivers on the two sides of a seam weld
 * into a non-manifold edge). */
static inline bool welded_link_condition(lod *s, uint32_t a, uint32_t b)
{
    uint32_t ra = s->remap[a], rb = s->remap[b];
    uint32_t tag_a = ++s->tag, tag_apex = ++s->tag;
    uint32_t w = a;
    do {
        for (uint32_t c = s->first_corner[w]; c != NONE; c = s->next_corner[c]) {
            uint32_t t = c / 3, j = c - t * 3;
            const uint32_t *x = s->tri + t * 3;
            if (x[0] == NONE)
                continue;
            uint32_t ends[2] = {s->remap[x[next_in_tri[j]]], s->remap[x[prev_in_tri[j]]]};
            bool has_b = ends[0] == rb || ends[1] == rb;
            for (int k = 0; k < 2; k++)
                if (ends[k] != ra && ends[k] != rb && s->mark[ends[k]] != tag_apex)
                    s->mark[ends[k]] = has_b ? tag_apex : tag_a;
        }
        w = s->wedge[w];
    } while (w != a);
    w = b;
    do {
        for (uint32_t c = s->first_corner[w]; c != NONE; c = s->next_corner[c]) {
            uint32_t t = c / 3, j = c - t * 3;
            const uint32_t *x = s->tri + t * 3;
            if (x[0] == NONE)
                continue;
            uint32_t ends[2] = {s->remap[x[next_in_tri[j]]], s->remap[x[prev_in_tri[j]]]};
            if (ends[0] == ra || ends[1] == ra)
                continue;
            for (int k = 0; k < 2; k++)
                if (ends[k] != rb && s->mark[ends[k]] == tag_a)
                    return false;
        }
        w = s->wedge[w];
    } while (w != b);
    return true;
}

#endif
