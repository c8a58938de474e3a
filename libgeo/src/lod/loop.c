/* The collapse loop (book §13.8, Figures 144-145): one collapse, guarded by
 * the tests of topology.h and applied to the state, and geo_lod_run_until's
 * passes, each costing every edge, sorting the edges and collapsing them
 * cheapest first (as meshoptimizer does), then the fold repair of the
 * result. */
#include <string.h>

#include "internal/error.h"
#include "lod/lod_state.h"
#include "lod/topology.h"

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

/* The uv the survivor of gone onto keep at p gets (as apply_collapse sets it). */
static void predict_uv(const lod *s, uint32_t keep, uint32_t gone, const double p[3], float uv[2])
{
    const float *uk = s->uvs + (size_t)keep * 2, *ug = s->uvs + (size_t)gone * 2;
    uv[0] = uk[0], uv[1] = uk[1];
    if (s->opt.mode != GEO_LOD_COLLAPSE)
        return;
    const double *qk = s->attr_channels ? s->attr_q + (size_t)keep * s->attr_stride : NULL;
    const double *qg = s->attr_channels ? s->attr_q + (size_t)gone * s->attr_stride : NULL;
    double area = s->attr_channels ? qk[s->attr_stride - 1] + qg[s->attr_stride - 1] : 0;
    if (s->attr_channels && s->attr_src[0] == s->uvs && !s->locked[keep] && area > 0) {
        /* The uv channels (the first two) at their best value for p
         * (geo_lod_attribute_place; without area it leaves the lerp). */
        for (uint32_t j = 0; j < 2; j++) {
            float value = (float)(((qk[j * 4] + qg[j * 4]) * p[0] + (qk[j * 4 + 1] + qg[j * 4 + 1]) * p[1] +
                                   (qk[j * 4 + 2] + qg[j * 4 + 2]) * p[2] + qk[j * 4 + 3] + qg[j * 4 + 3]) /
                                  (s->attr_w[j] * area));
            if (isfinite(value))
                uv[j] = value;
        }
        return;
    }
    const float *pk = s->pos + (size_t)keep * 3, *pg = s->pos + (size_t)gone * 3;
    double d[3] = {(double)pg[0] - pk[0], (double)pg[1] - pk[1], (double)pg[2] - pk[2]};
    double len2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    double t = len2 > 0 ? ((p[0] - pk[0]) * d[0] + (p[1] - pk[1]) * d[1] + (p[2] - pk[2]) * d[2]) / len2 : 0;
    float u = (float)(t < 0 ? 0 : (t > 1 ? 1 : t));
    for (int k = 0; k < 2; k++)
        uv[k] += u * (ug[k] - uv[k]);
}

/* Whether the faces around v (but those with `other`, which vanish) keep
 * the sign of their uv area, and enough of it, and do not stretch their
 * texture much more than before (unless within an isometric map's
 * stretch), with v moved to p and its uv to uv. */
static bool uv_turns_ok(const lod *s, uint32_t v, uint32_t other, const double p[3], const float uv[2])
{
    const float *uo = s->uvs + (size_t)v * 2, *pv = s->pos + (size_t)v * 3;
    const double from[3] = {pv[0], pv[1], pv[2]};
    for (uint32_t c = s->first_corner[v]; c != NONE; c = s->next_corner[c]) {
        uint32_t t = c / 3, j = c - t * 3;
        const uint32_t *x = s->tri + (size_t)t * 3;
        if (x[0] == NONE)
            continue;
        uint32_t u = x[next_in_tri[j]], w = x[prev_in_tri[j]];
        if (u == other || w == other)
            continue;
        const float *uu = s->uvs + (size_t)u * 2, *uw = s->uvs + (size_t)w * 2;
        const float *pu = s->pos + (size_t)u * 3, *pw = s->pos + (size_t)w * 3;
        double before, after;
        double stretch_before = lod_uv_stretch2(from, pu, pw, uo, uu, uw, &before);
        double stretch_after = lod_uv_stretch2(p, pu, pw, uv, uu, uw, &after);
        if (before > 0 ? !(after > LOD_UV_AREA_KEEP * before) : (before < 0 && !(after < LOD_UV_AREA_KEEP * before)))
            return false;
        if (stretch_after > LOD_UV_STRETCH_GROWTH * stretch_before && stretch_after > s->uv_stretch_ref)
            return false;
    }
    return true;
}

/* Whether the collapse of gone onto keep at p keeps every face's uv orientation. */
static bool uvs_hold(const lod *s, uint32_t keep, uint32_t gone, const double p[3])
{
    float uv[2];
    predict_uv(s, keep, gone, p, uv);
    return uv_turns_ok(s, gone, keep, p, uv) && uv_turns_ok(s, keep, gone, p, uv);
}

/* Applies the collapse of `gone` onto `keep` at p (its tests passed). */
static void apply_collapse(lod *s, uint32_t keep, uint32_t gone, const double p[3], const uint32_t *shared,
                           uint32_t shared_count)
{
    s->clock++;
    if (s->opt.mode == GEO_LOD_COLLAPSE && (s->uvs || s->colors || s->normals)) /* else nothing to blend */
        lerp_attributes(s, keep, gone, p);
    if (s->attr_channels) {
        /* Seam vertices keep the interpolated attributes: both sides stay on their seam. */
        if (s->opt.mode == GEO_LOD_COLLAPSE && !s->locked[keep]) {
            geo_lod_attribute_place(s, keep, gone, p);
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
}

/* Tries a candidate under `rule`; *done asks the caller to stop (error
 * limit), *refused says the collapse was invalid where it stands (topology
 * or orientation). A collapse along a seam moves both sides at once (the
 * twin edge's too), and is made only when both pass every test. */
geo_status geo_lod_try_collapse(lod *s, candidate c, collapse_rule rule, bool *done, bool *refused)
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
    /* The twin collapse, gone2 onto keep2, of a seam edge. */
    uint32_t keep2 = NONE, gone2 = NONE;
    if (s->any_seam && s->locked[a] && s->locked[b] && (s->locked[a] == LOD_SEAM || s->locked[b] == LOD_SEAM) &&
        s->locked[a] != LOD_MATERIAL && s->locked[b] != LOD_MATERIAL) {
        uint32_t a2, b2;
        if (!geo_lod_seam_twin(s, a, b, &a2, &b2))
            return GEO_OK; /* cannot happen: the cost was finite */
        /* geo_lod_seam_twin pairs the seam end first. */
        uint32_t first = s->locked[a] == LOD_SEAM ? a : b;
        uint32_t twin_a = first == a ? a2 : b2, twin_b = first == a ? b2 : a2;
        keep2 = keep == a ? twin_a : twin_b;
        gone2 = keep == a ? twin_b : twin_a;
    }
    uint32_t shared[2], shared_count, shared2[2], shared2_count = 0;
    const float to[3] = {(float)p[0], (float)p[1], (float)p[2]};
    bool turns_ok, turns2_ok = true;
    /* An interior edge joining two boundary vertices would pinch the surface. */
    bool topology_ok = link_condition(s, a, b, to, !rule.deep, &turns_ok, shared, &shared_count) &&
                       !(s->border[a] && s->border[b] && shared_count == 2);
    if (topology_ok && keep2 != NONE)
        topology_ok = link_condition(s, keep2, gone2, to, !rule.deep, &turns2_ok, shared2, &shared2_count) &&
                      shared2_count == 1;
    if (topology_ok && s->remap && (s->wedge[a] != a || s->wedge[b] != b))
        topology_ok = welded_link_condition(s, a, b);
    if (!topology_ok) {
        if (s->stats)
            s->stats->rejected_topology++;
        *refused = true;
        return GEO_OK;
    }
    double weight = s->q[a].w + s->q[b].w;
    if (keep2 != NONE)
        weight += s->q[keep2].w + s->q[gone2].w;
    double error = sqrt(cost / (weight > LOD_WEIGHT_FLOOR ? weight : LOD_WEIGHT_FLOOR)); /* fmax, without the call */
    turns_ok = turns_ok && turns2_ok;
    if (turns_ok && s->uvs && s->remap)
        turns_ok = uvs_hold(s, keep, gone, p) && (keep2 == NONE || uvs_hold(s, keep2, gone2, p));
    if (rule.deep && turns_ok)
        turns_ok = keeps_orientation_deep(s, gone, keep, p) && keeps_orientation_deep(s, keep, gone, p);
    if (rule.deep && turns_ok && keep2 != NONE)
        turns_ok = keeps_orientation_deep(s, gone2, keep2, p) && keeps_orientation_deep(s, keep2, gone2, p);
    if (!turns_ok) {
        if (s->stats)
            s->stats->rejected_flip++;
        *refused = true;
        return GEO_OK;
    }
    if (rule.max_error > 0 && error > rule.max_error) {
        *done = true; /* signals the caller to stop */
        return GEO_OK;
    }
    if (s->stats && error > s->stats->error)
        s->stats->error = error;
    s->worst = error > s->worst ? error : s->worst;
    apply_collapse(s, keep, gone, p, shared, shared_count);
    if (keep2 != NONE)
        apply_collapse(s, keep2, gone2, p, shared2, shared2_count);
    *done = false;
    return GEO_OK;
}

/* Orders ids [0, n) by their non-negative float costs (given as bits):
 * two 11-bit counting passes over the top 22 bits (exponent and 14 bits of
 * mantissa, ties in id order). Finer differences than 1 part in 16384 do not
 * matter to a pass that takes everything up to 1.5 x its goal's cost. */
static void sort_by_cost(const uint32_t *bits, uint32_t n, uint32_t *order, uint32_t *tmp)
{
    uint32_t lo[LOD_RADIX_SIZE + 1] = {0}, hi[LOD_RADIX_SIZE + 1] = {0};
    for (uint32_t i = 0; i < n; i++) {
        lo[((bits[i] >> LOD_COST_SORT_SHIFT) & LOD_RADIX_MASK) + 1]++;
        hi[((bits[i] >> (LOD_COST_SORT_SHIFT + LOD_RADIX_BITS)) & LOD_RADIX_MASK) + 1]++;
    }
    for (int i = 0; i < LOD_RADIX_SIZE; i++) {
        lo[i + 1] += lo[i];
        hi[i + 1] += hi[i];
    }
    for (uint32_t i = 0; i < n; i++)
        tmp[lo[(bits[i] >> LOD_COST_SORT_SHIFT) & LOD_RADIX_MASK]++] = i;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t id = tmp[i];
        order[hi[(bits[id] >> (LOD_COST_SORT_SHIFT + LOD_RADIX_BITS)) & LOD_RADIX_MASK]++] = id;
    }
}

/* Faces whose texture is stretched far beyond an isometric map's (a uv
 * triangle squeezed nearly to a line) dominate the L2 stretch of the whole
 * mesh: one face of a 52,000-face atlas can hold 80% of it. Once the loop
 * is done they go, each through the cheapest of its edges that passes
 * every test within the rule's error (the worst so far: the result's
 * error stays), leaving the result a few faces under its target. */
static geo_status collapse_stretched(lod *s, collapse_rule rule)
{
    if (!s->uvs || !s->remap || !(s->uv_stretch_ref > 0))
        return GEO_OK;
    for (uint32_t t = 0; t < s->nt; t++) {
        const uint32_t *x = s->tri + (size_t)t * 3;
        if (x[0] == NONE)
            continue;
        const float *p0 = s->pos + (size_t)x[0] * 3;
        const double q0[3] = {p0[0], p0[1], p0[2]};
        double uv_area2;
        double st2 = lod_uv_stretch2(q0, s->pos + (size_t)x[1] * 3, s->pos + (size_t)x[2] * 3, s->uvs + (size_t)x[0] * 2,
                                     s->uvs + (size_t)x[1] * 2, s->uvs + (size_t)x[2] * 2, &uv_area2);
        if (!(st2 > LOD_UV_STRETCH_EXTREME * s->uv_stretch_ref))
            continue;
        uint32_t order[3] = {0, 1, 2};
        double cost[3];
        for (uint32_t k = 0; k < 3; k++) {
            double p[3];
            uint32_t keep;
            cost[k] = edge_cost(s, x[k], x[k == 2 ? 0 : k + 1], p, &keep);
        }
        for (int i = 0; i < 3; i++)
            for (int j = i + 1; j < 3; j++)
                if (cost[order[j]] < cost[order[i]]) {
                    uint32_t tmp = order[i];
                    order[i] = order[j], order[j] = tmp;
                }
        for (int i = 0; i < 3 && x[0] != NONE; i++) {
            uint32_t k = order[i];
            if (!isfinite(cost[k]))
                break;
            candidate c = {0, x[k], x[k == 2 ? 0 : k + 1], s->clock};
            bool done, refused;
            uint64_t before = s->live_tris;
            geo_status st = geo_lod_try_collapse(s, c, rule, &done, &refused);
            if (st)
                return st;
            if (s->live_tris < before)
                break;
        }
    }
    return GEO_OK;
}

/* Collapses until the triangle count reaches `target` (or the error limit),
 * in passes (as meshoptimizer does): each pass costs every edge, sorts them,
 * and collapses them cheapest first while neither end has moved in this
 * pass. Greedy within a pass, sequential in memory, no heap to maintain. */
geo_status geo_lod_run_until(lod *s, uint64_t target, double max_error, bool *exhausted)
{
    *exhausted = false;
    uint32_t *corners = NULL, *bits = NULL, *order = NULL, *scratch = NULL, *live = NULL;
    size_t cap = 0, list_cap = 0;
    bool rescue = false;
    geo_status st = GEO_OK;
    /* Live triangles, compacted as each pass walks them. */
    uint32_t live_count = 0;
    const geo_allocator *al = s->allocator;
    size_t live_bytes = ((size_t)s->nt + 1) * sizeof *live;
    live = geo_alloc(al, live_bytes);
    if (!live)
        return geo_fail_oom();
    for (uint32_t t = 0; t < s->nt; t++)
        if (!tri_dead(s, t))
            live[live_count++] = t;
    /* Closed surfaces skip the boundary-edge test of every triangle. */
    bool any_border = s->nv > 0 && memchr(s->border, 1, s->nv) != NULL;
    bool avx = geo_lod_cpu_has_avx();
    collapse_rule rule = {max_error, false};
    while (s->live_tris > target && !st) {
        size_t need = (size_t)s->live_tris * 3;
        if (need > cap) {
            geo_free(al, corners, cap * sizeof *corners);
            cap = need;
            if (!(corners = geo_alloc(al, cap * sizeof *corners))) {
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
                    if (a > b && s->border[a] && s->border[b] && geo_lod_is_boundary_edge(s, a, b))
                        corners[named++] = t * 3 + k;
                }
            }
        }
        /* The edges' lists, sized for the edges named (about half the
         * corners) rather than every corner. */
        if (named > list_cap) {
            geo_free(al, bits, list_cap * sizeof *bits);
            geo_free(al, order, list_cap * sizeof *order);
            geo_free(al, scratch, list_cap * sizeof *scratch);
            list_cap = named;
            bits = geo_alloc(al, list_cap * sizeof *bits);
            order = geo_alloc(al, list_cap * sizeof *order);
            scratch = geo_alloc(al, list_cap * sizeof *scratch);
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
        geo_lod_cost_corners(s, uncosted_corner, uncosted_a, uncosted_b, uncosted, avx);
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
        float limit = rescue || goal >= m ? INFINITY : LOD_PASS_COST_FACTOR * goal_cost;
        uint64_t allowed = rescue ? goal / LOD_RESCUE_DIVISOR + 1 : goal;
        uint32_t stamp = s->clock, done_here = 0;
        for (uint32_t i = 0; i < m && s->live_tris > target && done_here < allowed; i++) {
            /* The candidates come in cost order, scattered over the mesh:
             * fetch a later one's triangle, and a nearer one's vertex
             * data, while this one is tried. */
            if (i + LOD_PREFETCH_FAR < m)
                prefetch(s->tri + corners[order[i + LOD_PREFETCH_FAR]] / 3 * 3);
            if (i + LOD_PREFETCH_NEAR < m) {
                uint32_t ahead = corners[order[i + LOD_PREFETCH_NEAR]];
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
            /* geo_lod_try_collapse's own first test, here so the common stale
             * candidate costs no call. */
            if (s->touched[c.a] > stamp || s->touched[c.b] > stamp)
                continue;
            bool stop, refused;
            uint64_t tris = s->live_tris;
            st = geo_lod_try_collapse(s, c, rule, &stop, &refused);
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
    geo_free(al, corners, cap * sizeof *corners);
    geo_free(al, bits, list_cap * sizeof *bits);
    geo_free(al, order, list_cap * sizeof *order);
    geo_free(al, scratch, list_cap * sizeof *scratch);
    geo_free(al, live, live_bytes);
    if (!st && s->worst > 0)
        st = collapse_stretched(s, (collapse_rule){s->worst, false});
    if (!st)
        st = geo_lod_repair_folds(s, target, max_error);
    return st;
}
