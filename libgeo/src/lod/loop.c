/* The collapse loop (book §13.8): geo_lod_run_until's passes, each costing every
 * edge, sorting the edges and collapsing them cheapest first (as
 * meshoptimizer does), then the fold repair of the result. */
#include <string.h>

#include "internal/error.h"
#include "lod/lod_state.h"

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
    if (!st)
        st = geo_lod_repair_folds(s, target, max_error);
    return st;
}
