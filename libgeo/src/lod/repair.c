/* Fold repair: the result checked against the source, faces turned against
 * it fixed by an edge swap (the book's Figure 144 in reverse), a collapse, or
 * moving a corner; and, when the loop stopped short of its target, the
 * collapses it refused tried again with the deep test. */
#include <stdlib.h>
#include <string.h>

#include "internal/error.h"
#include "lod/lod_state.h"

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
    return geo_lod_agrees_with_source_near(s, n, c, x);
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
    /* The one twin may be the reversed one (w -> u, found only on faces
     * folded onto each other, as in collinear or coincident input), which
     * leaves no y to swap to. */
    if (twins != 1 || c2u == NONE || y == x)
        return false;
    if (tri_material(s, t) != tri_material(s, c2u / 3))
        return false; /* the diagonal is a material boundary */
    /* u and w each lose a face: at three they would be left with two faces
     * on the same two neighbours. */
    uint32_t faces_u = 0, faces_w = 0;
    for (uint32_t c = s->first_corner[u]; c != NONE; c = s->next_corner[c])
        faces_u += s->tri[(c / 3) * 3] != NONE;
    for (uint32_t c = s->first_corner[w]; c != NONE; c = s->next_corner[c])
        faces_w += s->tri[(c / 3) * 3] != NONE;
    if (faces_u <= LOD_SWAP_MIN_FACES || faces_w <= LOD_SWAP_MIN_FACES || s->border[u] || s->border[w])
        return false;
    /* The new diagonal x-y must not exist already, in position space too
     * (through every wedge of x's position) where vertices share positions. */
    uint32_t wx = x;
    do {
        for (uint32_t c = s->first_corner[wx]; c != NONE; c = s->next_corner[c]) {
            const uint32_t *z = s->tri + (size_t)(c / 3) * 3;
            if (z[0] == NONE)
                continue;
            if (z[0] == y || z[1] == y || z[2] == y)
                return false;
            if (s->remap && (s->remap[z[0]] == s->remap[y] || s->remap[z[1]] == s->remap[y] ||
                             s->remap[z[2]] == s->remap[y]))
                return false;
        }
        wx = s->remap ? s->wedge[wx] : x;
    } while (wx != x);
    /* New faces (u, y, x) and (y, w, x): both must face the way of the
     * source and of the old pair (no fold of the quad). */
    float n1[3], c1[3], n2[3], c2[3], no[3], co[3];
    face_normal_centroid(s, u, y, x, n1, c1);
    face_normal_centroid(s, y, w, x, n2, c2);
    face_normal_centroid(s, u, w, x, no, co);
    float d = n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2];
    uint32_t h1[3] = {u, y, x}, h2[3] = {y, w, x};
    if (!(d > 0) || !geo_lod_agrees_with_source_near(s, n1, c1, h1) || !geo_lod_agrees_with_source_near(s, n2, c2, h2))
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
        for (int step = 0; step < 2 * LOD_MOVE_STEPS; step++) {
            /* Each aim in full, then less of the way to it. */
            const float *aim = step < LOD_MOVE_STEPS ? s->src->positions + (size_t)v * 3 : ring;
            const float w = 1.0f - LOD_MOVE_STEP * (float)(step % LOD_MOVE_STEPS);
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
                fits = nn > LOD_DEGENERATE_AREA2 * ll && geo_lod_agrees_with_source_near(s, n, centroid, hint);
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
        if (!(d > 0) || d * d < LOD_SUSPICIOUS_COS2 * nn * aa)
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
static geo_status finish_deep(lod *s, uint64_t target, double max_error)
{
    if (max_error > 0 || s->live_tris <= target)
        return GEO_OK; /* an error limit may have stopped the run */
    if (!s->grid && !geo_lod_grid_build(s))
        return geo_fail_oom();
    size_t list_bytes = ((size_t)s->live_tris * 3 + 1) * sizeof(deep_candidate);
    deep_candidate *list = geo_alloc(s->allocator, list_bytes);
    if (!list)
        return geo_fail_oom();
    const collapse_rule deep_rule = {0, true}; /* no error limit here: none stopped the run */
    geo_status st = GEO_OK;
    for (int round = 0; round < LOD_DEEP_ROUNDS && s->live_tris > target && !st; round++) {
        size_t n = 0;
        for (uint32_t t = 0; t < s->nt; t++) {
            if (tri_dead(s, t))
                continue;
            for (uint32_t k = 0; k < 3; k++) {
                uint32_t a = s->tri[t * 3 + k], b = s->tri[t * 3 + (k == 2 ? 0 : k + 1)];
                if (a > b && !geo_lod_is_boundary_edge(s, a, b))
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
            st = geo_lod_try_collapse(s, c, deep_rule, &stop, &refused);
        }
        if (s->live_tris == before)
            break;
    }
    geo_free(s->allocator, list, list_bytes);
    return st;
}

/* One collapse made to repair a fold: no worse than what the target already
 * cost (unless the target is still ahead), with the new faces checked
 * against the source. *ok says whether it collapsed. */
static geo_status repair_collapse(lod *s, uint32_t a, uint32_t b, uint64_t target, double max_error, bool *ok)
{
    candidate c = {0, a, b, s->clock};
    bool stop, refused;
    uint64_t before = s->live_tris;
    collapse_rule rule = {s->live_tris <= target ? s->worst : max_error, true};
    geo_status st = geo_lod_try_collapse(s, c, rule, &stop, &refused);
    *ok = s->live_tris < before;
    return st;
}

/* Final check of the result: faces that turned against the source are
 * repaired by swapping one of their edges, or collapsing one away, where
 * that helps. Progressive meshes are left alone (their records know only
 * collapses). Coarse results (at most 1/32 of the input, where big faces
 * fold over thin parts) have every face tested against the source; finer
 * ones only the faces that face_suspicious picks, so the source grid is
 * built only when some face needs it. */
geo_status geo_lod_repair_folds(lod *s, uint64_t target, double max_error)
{
    if (s->records || s->live_tris == 0)
        return GEO_OK;
    geo_status st = finish_deep(s, target, max_error);
    if (st)
        return st;
    bool every = target * LOD_UNIFORM_WEIGHT_DIVISOR <= s->nt;
    uint32_t *bad = NULL, bad_count = 0;
    size_t bad_bytes = 0;
    for (uint32_t t = 0; t < s->nt; t++) {
        if (s->tri[t * 3] == NONE || (!every && !face_suspicious(s, s->tri + (size_t)t * 3)))
            continue;
        if (!bad && !(bad = geo_alloc(s->allocator, bad_bytes = ((size_t)s->live_tris + 1) * sizeof *bad)))
            return geo_fail_oom();
        bad[bad_count++] = t;
    }
    if (bad_count == 0)
        return GEO_OK;
    /* Every candidate is queried once; later rounds revisit the ones left
     * (a repair checks the faces it makes itself). A query or two on a
     * triangle mesh costs less without the grid than building it. */
    if (!s->grid && (bad_count > 2 || !geo_lod_triangle_source(s) || !geo_lod_measure_longest_edge(s)) && !geo_lod_grid_build(s)) {
        geo_free(s->allocator, bad, bad_bytes);
        return geo_fail_oom();
    }
    uint32_t kept = 0;
    for (uint32_t i = 0; i < bad_count; i++)
        if (!face_agrees(s, bad[i]))
            bad[kept++] = bad[i];
    bad_count = kept;
    if (bad_count && !s->grid && !geo_lod_grid_build(s)) {
        geo_free(s->allocator, bad, bad_bytes);
        return geo_fail_oom();
    }
    for (int round = 0; round < LOD_REPAIR_ROUNDS && bad_count; round++) {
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
                geo_status st = repair_collapse(s, x[j], x[j == 2 ? 0 : j + 1], target, max_error, &ok);
                if (st) {
                    geo_free(s->allocator, bad, bad_bytes);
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
                    geo_status st = repair_collapse(s, y[k], y[k == 2 ? 0 : k + 1], target, max_error, &ok);
                    if (st) {
                        geo_free(s->allocator, bad, bad_bytes);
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
    geo_free(s->allocator, bad, bad_bytes);
    return GEO_OK;
}
