/* The sweep that finds crossing rings (polygon_crossings.c) against every
 * pair of segments tried by brute force, in exact integer arithmetic, on
 * random rings over a small grid: shared corners, corners on edges,
 * collinear overlaps, vertical and repeated points all come up often. */
#include "testutil.h"

#include <stdint.h>
#include <stdlib.h>

#include "internal/polygon.h"

enum { MAX_POINTS = 64 };

typedef struct rings {
    double xy[2 * MAX_POINTS];
    uint32_t offsets[8];
    uint32_t count;
} rings;

static int64_t orient(const double *a, const double *b, const double *c)
{
    int64_t v = ((int64_t)b[0] - (int64_t)a[0]) * ((int64_t)c[1] - (int64_t)a[1]) -
                ((int64_t)b[1] - (int64_t)a[1]) * ((int64_t)c[0] - (int64_t)a[0]);
    return (v > 0) - (v < 0);
}

static bool same(const double *p, const double *q)
{
    return p[0] == q[0] && p[1] == q[1];
}

static bool inside_segment(const double *a, const double *b, const double *p)
{
    if (same(p, a) || same(p, b))
        return false;
    return (p[0] - a[0]) * (p[0] - b[0]) <= 0 && (p[1] - a[1]) * (p[1] - b[1]) <= 0;
}

/* the point of ring r before point i at another position */
static const double *before(const rings *g, uint32_t r, uint32_t i)
{
    uint32_t s = g->offsets[r], e = g->offsets[r + 1];
    const double *p = g->xy + 2 * i;
    for (uint32_t k = i, step = 0; step < e - s; step++) {
        k = k > s ? k - 1 : e - 1;
        if (!same(g->xy + 2 * k, p))
            return g->xy + 2 * k;
    }
    return p;
}

/* A crossing as the triangulation's checks define it: interiors meeting
 * at one point, or a ring passing from one side of an edge to the other
 * at a corner inside it. Segment (r, i) runs from point i to the next. */
static bool brute_cross(const rings *g, uint32_t r1, uint32_t i, uint32_t r2, uint32_t j)
{
    uint32_t i2 = i + 1 < g->offsets[r1 + 1] ? i + 1 : g->offsets[r1];
    uint32_t j2 = j + 1 < g->offsets[r2 + 1] ? j + 1 : g->offsets[r2];
    const double *p = g->xy + 2 * i, *q = g->xy + 2 * i2, *r = g->xy + 2 * j, *u = g->xy + 2 * j2;
    int64_t o1 = orient(p, q, r), o2 = orient(p, q, u), o3 = orient(r, u, p), o4 = orient(r, u, q);
    if (o1 * o2 < 0 && o3 * o4 < 0)
        return true;
    if (o1 == 0 && o2 != 0 && inside_segment(p, q, r) && orient(p, q, before(g, r2, j)) * o2 < 0)
        return true;
    if (o3 == 0 && o4 != 0 && inside_segment(r, u, p) && orient(r, u, before(g, r1, i)) * o4 < 0)
        return true;
    return false;
}

static bool degenerate(const rings *g, uint32_t r, uint32_t i)
{
    uint32_t i2 = i + 1 < g->offsets[r + 1] ? i + 1 : g->offsets[r];
    return same(g->xy + 2 * i, g->xy + 2 * i2);
}

static uint32_t next_random(uint32_t *state)
{
    *state ^= *state << 13, *state ^= *state >> 17, *state ^= *state << 5;
    return *state;
}

/* Returns whether the rings cross. */
static bool check_case(const rings *g)
{
    geo_polygon2d poly = {g->xy, g->offsets, g->count};
    geo_ring_index ix;
    uint32_t problems = 0;
    assert_geo_ok(geo_ring_index_build(&poly, NULL, &ix));
    assert_geo_ok(geo_ring_index_check(&ix, &problems));
    bool any = false;
    for (uint32_t r1 = 0; r1 < g->count; r1++)
        for (uint32_t i = g->offsets[r1]; i < g->offsets[r1 + 1]; i++)
            for (uint32_t r2 = r1; r2 < g->count; r2++)
                for (uint32_t j = r2 == r1 ? i + 1 : g->offsets[r2]; j < g->offsets[r2 + 1]; j++) {
                    if (degenerate(g, r1, i) || degenerate(g, r2, j) || !brute_cross(g, r1, i, r2, j))
                        continue;
                    any = true;
                    /* one of the two rings is told (or taken out by another crossing) */
                    const geo_ring_report *a = &ix.rings[r1], *b = &ix.rings[r2];
                    assert_true(a->crosses_itself || a->crosses_ring || a->crossed || b->crosses_itself ||
                                b->crosses_ring || b->crossed);
                }
    assert_int_equal(ix.any_crossing, any);
    /* every crossing told is one */
    for (uint32_t r = 0; r < g->count; r++) {
        const geo_ring_report *rep = &ix.rings[r];
        if (rep->crosses_itself)
            assert_true(brute_cross(g, r, g->offsets[r] + rep->self_edge, r, g->offsets[r] + rep->self_other_edge));
        if (rep->crosses_ring) {
            assert_true(rep->cross_ring < r);
            assert_true(brute_cross(g, r, g->offsets[r] + rep->cross_edge, rep->cross_ring,
                                    g->offsets[rep->cross_ring] + rep->cross_other_edge));
        }
    }
    geo_ring_index_free(&ix);
    return any;
}

static void test_sweep_matches_brute_force(void **state)
{
    (void)state;
    uint32_t seed = 12345, crossing = 0, cases = 20000;
    for (uint32_t c = 0; c < cases; c++) {
        rings g;
        uint32_t grid = 3 + next_random(&seed) % 6;
        g.count = 1 + next_random(&seed) % 4;
        g.offsets[0] = 0;
        for (uint32_t r = 0; r < g.count; r++) {
            uint32_t n = 3 + next_random(&seed) % 8;
            for (uint32_t k = 0; k < n; k++) {
                uint32_t i = g.offsets[r] + k;
                g.xy[2 * i] = next_random(&seed) % grid;
                g.xy[2 * i + 1] = next_random(&seed) % grid;
            }
            g.offsets[r + 1] = g.offsets[r] + n;
        }
        crossing += check_case(&g);
    }
    /* both kinds came up often */
    assert_true(crossing > cases / 10 && crossing < cases - cases / 10);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sweep_matches_brute_force),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
