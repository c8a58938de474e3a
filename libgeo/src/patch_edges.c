/* The patch tessellator's edge topology: which patch edges and corners
 * are shared (classes of equal float control points, found by sorting),
 * the vertex numbering that follows from them, and the adaptive step
 * counts (Filip et al. 1986) made equal across shared edges. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/patch.h"
#include "internal/union_find.h"

/* Welding by topology (the patch tessellator's). Which grid points of
 * different patches are one vertex is decided from the control points
 * before anything is evaluated. The grid's border points are
 * computed from float copies of their own edge's control points, by an
 * expression that gives the same bits whichever way a side runs along the
 * edge; so two patch edges with equal float control points (up to reversal)
 * carry bit-identical points, and corners with equal float control points
 * are one point. Only those border points are welded, by that topology;
 * interior grid points are unique by construction and need no lookup.
 * Knowing the classes up front also gives the exact vertex count, so the
 * mesh is allocated once at its final size. */

enum { EDGE_REVERSED = 1, EDGE_DEGENERATE = 2 };

/* The float copy of a control point the grid kernels start from; + 0.0f
 * turns -0 into +0, so the two zeros weld. */
static void control_point_f(const double *cp, float out[3])
{
    for (int d = 0; d < 3; d++)
        out[d] = (float)cp[d] + 0.0f;
}

/* Control points of edge e of a patch in the patch's own direction:
 * e = 0: v = 0 (i = 0..3, j = 0) along u;  1: v = 1 along u;
 *     2: u = 0 (j = 0..3) along v;         3: u = 1 along v. */
static void patch_edge(const double *cp, int e, float out[12])
{
    for (int k = 0; k < 4; k++) {
        int i = e == 0 || e == 1 ? k : (e == 2 ? 0 : 3);
        int j = e == 2 || e == 3 ? k : (e == 0 ? 0 : 3);
        control_point_f(cp + (i * 4 + j) * 3, out + k * 3);
    }
}

/* Lexicographic comparison of the point sequence with its reverse: the
 * smaller one is the edge's canonical orientation, the same from both sides. */
static bool edge_reversed(const float e[12])
{
    for (int k = 0; k < 4; k++)
        for (int d = 0; d < 3; d++) {
            float a = e[k * 3 + d], b = e[(3 - k) * 3 + d];
            if (a != b)
                return b < a;
        }
    return false;
}

/* All four control points equal: the edge collapses to its corner (teapot lid and bottom). */
static bool edge_degenerate(const float e[12])
{
    for (int k = 1; k < 4; k++)
        if (memcmp(e, e + k * 3, 3 * sizeof(float)) != 0)
            return false;
    return true;
}

/* A patch edge (slot 4p + e) or corner (slot 4p + c) by its float control
 * points in canonical orientation; for edges also the steps along it, so
 * edges tessellated differently never share a class. */
typedef struct edge_key {
    float c[12];
    uint32_t steps;
    uint32_t slot;
} edge_key;

static int edge_key_cmp(const void *a, const void *b)
{
    const edge_key *x = a, *y = b;
    for (int k = 0; k < 12; k++)
        if (x->c[k] != y->c[k])
            return x->c[k] < y->c[k] ? -1 : 1;
    if (x->steps != y->steps)
        return x->steps < y->steps ? -1 : 1;
    /* slots break ties, so the order (and each class's first slot) is the same on every run */
    return x->slot < y->slot ? -1 : x->slot > y->slot;
}

static bool edge_key_same(const edge_key *x, const edge_key *y)
{
    return x->steps == y->steps && memcmp(x->c, y->c, sizeof x->c) == 0;
}

/* Sorts the keys and sets class[slot] to the smallest slot of its class. */
static void classify_keys(edge_key *keys, uint32_t n, uint32_t *class_of)
{
    qsort(keys, n, sizeof *keys, edge_key_cmp);
    for (uint32_t i = 0, first = 0; i < n; i++) {
        if (i > 0 && !edge_key_same(&keys[i - 1], &keys[i]))
            first = i;
        class_of[keys[i].slot] = keys[first].slot;
    }
}

/* Edge classes of all patches: class_of[4p + e] and flags[4p + e]
 * (EDGE_REVERSED, EDGE_DEGENERATE; degenerate edges get no class).
 * steps: per patch (nu, nv), or NULL to ignore step counts. */
static geo_status classify_edges(const geo_patch_set *set, const uint32_t *steps, uint32_t *class_of, uint8_t *flags)
{
    size_t key_bytes = (size_t)set->patch_count * 4 * sizeof(edge_key);
    edge_key *keys = geo_alloc(set->allocator, key_bytes);
    if (!keys)
        return geo_fail_oom();
    uint32_t nk = 0;
    for (uint32_t p = 0; p < set->patch_count; p++)
        for (int e = 0; e < 4; e++) {
            uint32_t slot = 4 * p + (uint32_t)e;
            float c[12];
            patch_edge(set->control + (size_t)p * 48, e, c);
            class_of[slot] = slot;
            flags[slot] = 0;
            if (edge_degenerate(c)) {
                flags[slot] = EDGE_DEGENERATE;
                continue;
            }
            edge_key *k = &keys[nk++];
            bool rev = edge_reversed(c);
            for (int q = 0; q < 4; q++)
                memcpy(k->c + q * 3, c + (rev ? 3 - q : q) * 3, 3 * sizeof(float));
            k->steps = steps ? steps[2 * p + (e < 2 ? 0 : 1)] : 0;
            k->slot = slot;
            flags[slot] = rev ? EDGE_REVERSED : 0;
        }
    classify_keys(keys, nk, class_of);
    geo_free(set->allocator, keys, key_bytes);
    return GEO_OK;
}

void geo_edge_welder_free(edge_welder *w)
{
    const geo_allocator *a = w->allocator;
    size_t slots = (size_t)w->patch_count * 4;
    geo_free(a, w->corner, slots * sizeof(uint32_t));
    geo_free(a, w->edge_first, slots * sizeof(uint32_t));
    geo_free(a, w->edge_flags, slots);
    geo_free(a, w->interior_first, (size_t)w->patch_count * sizeof(uint32_t));
    memset(w, 0, sizeof *w);
}

geo_status geo_edge_welder_init(edge_welder *w, const geo_patch_set *set, const uint32_t *steps)
{
    static const int corner_cp[4] = {0, 12, 3, 15}; /* P_00, P_30, P_03, P_33 */
    uint32_t slots = set->patch_count * 4;
    const geo_allocator *a = set->allocator;
    memset(w, 0, sizeof *w);
    w->allocator = a;
    w->patch_count = set->patch_count;
    w->corner = geo_alloc(a, (size_t)slots * sizeof(uint32_t));
    w->edge_first = geo_alloc(a, (size_t)slots * sizeof(uint32_t));
    w->edge_flags = geo_alloc(a, slots);
    w->interior_first = geo_alloc(a, (size_t)set->patch_count * sizeof(uint32_t));
    uint32_t *edge_class = geo_alloc(a, (size_t)slots * sizeof(uint32_t));
    uint32_t *corner_class = geo_alloc(a, (size_t)slots * sizeof(uint32_t));
    edge_key *keys = geo_alloc(a, (size_t)slots * sizeof *keys);
    geo_status s = GEO_OK;
    if (!w->corner || !w->edge_first || !w->edge_flags || !w->interior_first || !edge_class || !corner_class || !keys)
        s = geo_fail_oom();
    if (!s)
        s = classify_edges(set, steps, edge_class, w->edge_flags);
    if (!s) {
        for (uint32_t p = 0; p < set->patch_count; p++)
            for (uint32_t c = 0; c < 4; c++) {
                edge_key *k = &keys[4 * p + c];
                memset(k, 0, sizeof *k);
                control_point_f(set->control + (size_t)p * 48 + corner_cp[c] * 3, k->c);
                k->slot = 4 * p + c;
            }
        classify_keys(keys, slots, corner_class);
        /* A class's first slot is its smallest, so it is numbered when its
         * first patch is reached; these arrays then hold the class's vertex. */
        /* every vertex stands for at least one grid point, so the count stays within the checked total */
        uint32_t next = 0;
        for (uint32_t p = 0; p < set->patch_count; p++) {
            for (uint32_t c = 0; c < 4; c++) {
                uint32_t slot = 4 * p + c, first = corner_class[slot];
                w->corner[slot] = first == slot ? next++ : w->corner[first];
            }
            for (uint32_t e = 0; e < 4; e++) {
                uint32_t slot = 4 * p + e, first = edge_class[slot], n = steps[2 * p + (e < 2 ? 0 : 1)];
                if (w->edge_flags[slot] & EDGE_DEGENERATE) {
                    w->edge_first[slot] = NO_VERTEX;
                } else if (first == slot) {
                    w->edge_first[slot] = next;
                    next += n - 1;
                } else {
                    w->edge_first[slot] = w->edge_first[first];
                }
            }
        }
        w->border_vertices = next;
        for (uint32_t p = 0; p < set->patch_count; p++) {
            w->interior_first[p] = next;
            next += (steps[2 * p] - 1) * (steps[2 * p + 1] - 1);
        }
        w->vertex_count = next;
    }
    geo_free(a, edge_class, (size_t)slots * sizeof(uint32_t));
    geo_free(a, corner_class, (size_t)slots * sizeof(uint32_t));
    geo_free(a, keys, (size_t)slots * sizeof *keys);
    if (s)
        geo_edge_welder_free(w);
    return s;
}

/* The vertices along edge e of patch p, ids[0..n] in the patch's own
 * direction (n steps), corners included; a collapsed edge is its corner. */
void geo_edge_welder_ids(const edge_welder *w, uint32_t p, uint32_t e, uint32_t n, uint32_t *ids)
{
    static const uint32_t ends[4][2] = {{0, 1}, {2, 3}, {0, 2}, {1, 3}};
    uint32_t slot = 4 * p + e, a = w->corner[4 * p + ends[e][0]], first = w->edge_first[slot];
    bool rev = w->edge_flags[slot] & EDGE_REVERSED;
    ids[0] = a;
    ids[n] = w->corner[4 * p + ends[e][1]];
    for (uint32_t t = 1; t < n; t++)
        ids[t] = first == NO_VERTEX ? a : first + (rev ? n - t : t) - 1;
}

/* Steps per direction from a flatness tolerance: the piecewise-linear
 * interpolant on an m x n grid of a bicubic deviates by at most
 * (1/8)(Duu/m^2 + 2 Duv/(m n) + Dvv/n^2), with Duu = 6 max|Δ²_u P|,
 * Dvv = 6 max|Δ²_v P|, Duv = 9 max|Δ_u Δ_v P| (Filip, Magedson, Markot 1986). */
static void flatness_steps(const double *cp, double tol, uint32_t cap, uint32_t *nu, uint32_t *nv)
{
    double duu = 0, dvv = 0, duv = 0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            const double *p = cp + (i * 4 + j) * 3;
            double a = 0, b = 0, c = 0;
            for (int d = 0; d < 3; d++) {
                if (i < 2) {
                    double t = p[d] - 2 * p[12 + d] + p[24 + d];
                    a += t * t;
                }
                if (j < 2) {
                    double t = p[d] - 2 * p[3 + d] + p[6 + d];
                    b += t * t;
                }
                if (i < 3 && j < 3) {
                    double t = p[d] - p[12 + d] - p[3 + d] + p[15 + d];
                    c += t * t;
                }
            }
            duu = fmax(duu, sqrt(a));
            dvv = fmax(dvv, sqrt(b));
            duv = fmax(duv, sqrt(c));
        }
    duu *= 6;
    dvv *= 6;
    duv *= 9;
    /* Each term gets a third of the budget. */
    double m = ceil(sqrt(duu * 3.0 / (8.0 * tol))), n = ceil(sqrt(dvv * 3.0 / (8.0 * tol)));
    m = fmax(m, 1);
    n = fmax(n, 1);
    while (2 * duv / (m * n) * 3.0 / 8.0 > tol && (m < cap || n < cap)) {
        if (m <= n && m < cap)
            m++;
        else if (n < cap)
            n++;
        else
            m++;
    }
    *nu = m > cap ? cap : (uint32_t)m;
    *nv = n > cap ? cap : (uint32_t)n;
}

/* Step counts per patch direction; directions joined by a shared edge (the
 * same edge classes the edge_welder uses) take their class's largest demand, so
 * every member meets the tolerance and shared edges get equal counts. */
geo_status geo_patch_plan_adaptive(const geo_patch_set *set, double tol, uint32_t cap, uint32_t *steps)
{
    uint32_t nodes = set->patch_count * 2, slots = set->patch_count * 4;
    const geo_allocator *a = set->allocator;
    uint32_t *parent = geo_alloc(a, (size_t)nodes * sizeof(uint32_t));
    uint32_t *best = geo_alloc_zeroed(a, (size_t)nodes * sizeof(uint32_t));
    uint32_t *class_of = geo_alloc(a, (size_t)slots * sizeof(uint32_t));
    uint8_t *flags = geo_alloc(a, slots);
    geo_status s = parent && best && class_of && flags ? GEO_OK : geo_fail_oom();
    if (!s)
        s = classify_edges(set, NULL, class_of, flags);
    if (!s) {
        for (uint32_t i = 0; i < nodes; i++)
            parent[i] = i;
        for (uint32_t p = 0; p < set->patch_count; p++)
            flatness_steps(set->control + (size_t)p * 48, tol, cap, &steps[2 * p], &steps[2 * p + 1]);
        for (uint32_t slot = 0; slot < slots; slot++) {
            uint32_t first = class_of[slot];
            if (flags[slot] & EDGE_DEGENERATE || first == slot)
                continue;
            uint32_t a = geo_uf_find(parent, 2 * (first / 4) + (first % 4 < 2 ? 0 : 1));
            uint32_t b = geo_uf_find(parent, 2 * (slot / 4) + (slot % 4 < 2 ? 0 : 1));
            if (a != b)
                parent[a] = b;
        }
        for (uint32_t i = 0; i < nodes; i++) {
            uint32_t r = geo_uf_find(parent, i);
            best[r] = steps[i] > best[r] ? steps[i] : best[r];
        }
        for (uint32_t i = 0; i < nodes; i++)
            steps[i] = best[geo_uf_find(parent, i)];
    }
    geo_free(a, parent, (size_t)nodes * sizeof(uint32_t));
    geo_free(a, best, (size_t)nodes * sizeof(uint32_t));
    geo_free(a, class_of, (size_t)slots * sizeof(uint32_t));
    geo_free(a, flags, slots);
    return s;
}
