/* Patches: both file formats agree, tessellation matches direct evaluation,
 * shared edges are watertight, adaptive tessellation meets its tolerance,
 * bad input fails cleanly. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/patch.h"
#include "geo/pn.h"

typedef struct edge_counts {
    uint64_t edges, boundary, nonmanifold, inconsistent;
} edge_counts;

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* Undirected edge use counts, computed here independently of libgeo. Bit 0
 * of each record keeps the direction, so two uses in the same direction
 * (inconsistent orientation) are seen too. */
static edge_counts count_edges(const geo_mesh *m, uint64_t **boundary_out, size_t *nb_out)
{
    size_t n = m->face_offsets[m->face_count];
    uint64_t *e = malloc(n * sizeof *e);
    size_t k = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t s = geo_mesh_face_size(m, f);
        for (uint32_t i = 0; i < s; i++) {
            uint32_t a = c[i], b = c[(i + 1) % s];
            uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
            e[k++] = (((uint64_t)lo << 32 | hi) << 1 | (a < b)) ;
        }
    }
    qsort(e, k, sizeof *e, cmp_u64);
    edge_counts r = {0, 0, 0, 0};
    uint64_t *boundary = malloc((k + 1) * sizeof *boundary);
    size_t nb = 0;
    for (size_t i = 0; i < k;) {
        size_t j = i;
        while (j < k && e[j] >> 1 == e[i] >> 1)
            j++;
        r.edges++;
        if (j - i == 1)
            boundary[nb++] = e[i] >> 1, r.boundary++;
        else if (j - i > 2)
            r.nonmanifold++;
        else if ((e[i] & 1) == (e[i + 1] & 1))
            r.inconsistent++;
        i = j;
    }
    free(e);
    if (boundary_out) {
        *boundary_out = boundary;
        *nb_out = nb;
    } else {
        free(boundary);
    }
    return r;
}

static geo_patch_set *subset(const geo_patch_set *s, const uint32_t *which, uint32_t n)
{
    geo_patch_set *out;
    assert_geo_ok(geo_patch_set_create(NULL, n, &out));
    for (uint32_t i = 0; i < n; i++)
        memcpy(out->control + (size_t)i * 48, s->control + (size_t)which[i] * 48, 48 * sizeof(double));
    return out;
}

static geo_patch_set *read_shared(const char *rel)
{
    char buf[4096];
    const char *path = test_shared_data(rel, buf, sizeof buf);
    if (!path)
        return NULL;
    geo_patch_set *s;
    assert_geo_ok(geo_patch_set_read(path, NULL, &s));
    return s;
}

static void test_formats_agree(void **state)
{
    (void)state;
    geo_patch_set *newell = read_shared("patches/teapot");
    geo_patch_set *bpt = read_shared("models/newell_teaset/teapot.bpt");
    if (!newell || !bpt) {
        geo_patch_set_destroy(newell);
        geo_patch_set_destroy(bpt);
        skip();
    }
    assert_int_equal(newell->patch_count, 32);
    assert_int_equal(bpt->patch_count, 32);
    for (size_t i = 0; i < 32 * 48; i++)
        assert_true(fabs(newell->control[i] - bpt->control[i]) < 1e-12);
    /* The documented quirk: lid-top patch 21 collapses its first row to (0, 0, 3.15). */
    for (int j = 0; j < 4; j++) {
        const double *c = newell->control + (20 * 16 + j) * 3;
        assert_true(c[0] == 0 && c[1] == 0 && c[2] == 3.15);
    }
    geo_patch_set_destroy(newell);
    geo_patch_set_destroy(bpt);
}

static double set_extent(const geo_patch_set *s)
{
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (size_t i = 0; i < (size_t)s->patch_count * 16; i++)
        for (int d = 0; d < 3; d++) {
            lo[d] = fmin(lo[d], s->control[i * 3 + d]);
            hi[d] = fmax(hi[d], s->control[i * 3 + d]);
        }
    return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

/* Every method's vertices against the double Bernstein sum at their (u, v). */
static void test_uniform_matches_direct(void **state)
{
    (void)state;
    geo_patch_set *ex;
    assert_geo_ok(geo_patch_set_example(NULL, &ex));
    const geo_eval_method methods[] = {GEO_EVAL_FORWARD_DIFFERENCE, GEO_EVAL_CASTELJAU, GEO_EVAL_BERNSTEIN,
                                       GEO_EVAL_HORNER};
    const uint32_t levels[] = {1, 5, 64, 130};
    double extent = set_extent(ex);
    for (int mi = 0; mi < 4; mi++)
        for (int li = 0; li < 4; li++) {
            for (uint32_t p = 0; p < ex->patch_count; p++) {
                geo_patch_set *one = subset(ex, &p, 1);
                geo_tessellate_options o = geo_tessellate_options_default();
                o.level = levels[li];
                o.method = methods[mi];
                o.uvs = true;
                o.no_weld = true;
                geo_mesh *m;
                geo_tessellate_stats st;
                assert_geo_ok(geo_patch_set_tessellate(one, &o, &m, &st));
                assert_int_equal(m->vertex_count, (levels[li] + 1) * (levels[li] + 1));
                assert_int_equal(st.points_evaluated, m->vertex_count);
                double worst = 0, worst_n = 0;
                for (uint32_t v = 0; v < m->vertex_count; v += (v % 7) + 1) {
                    double pos[3], nrm[3];
                    geo_patch_evaluate(one, 0, m->uvs[v * 2], m->uvs[v * 2 + 1], pos, nrm);
                    for (int d = 0; d < 3; d++) {
                        worst = fmax(worst, fabs(pos[d] - m->positions[v * 3 + d]));
                        worst_n = fmax(worst_n, fabs(nrm[d] - m->normals[v * 3 + d]));
                    }
                }
                if (worst > 2e-6 * extent)
                    fail_msg("method %d level %u: deviation %g > 2e-6 * %g", mi, levels[li], worst, extent);
                assert_true(worst_n < 1e-4);
                geo_mesh_destroy(m);
                geo_patch_set_destroy(one);
            }
        }
    geo_patch_set_destroy(ex);
}

/* Forward differencing over 4096 steps in either direction stays within
 * 2e-6 of the extent of the double Bernstein sum (the rows are where the
 * differences accumulate; the columns come from per-column sums). */
static void test_grid_long_runs(void **state)
{
    (void)state;
    geo_patch_set *ex;
    assert_geo_ok(geo_patch_set_example(NULL, &ex));
    double extent = set_extent(ex);
    const uint32_t shapes[2][2] = {{8, 4096}, {4096, 8}};
    for (int si = 0; si < 2; si++) {
        uint32_t nu = shapes[si][0], nv = shapes[si][1];
        float *grid = malloc((size_t)(nu + 1) * (nv + 1) * 12);
        for (uint32_t p = 0; p < ex->patch_count; p++) {
            assert_geo_ok(geo_patch_grid(ex, p, nu, nv, GEO_EVAL_FORWARD_DIFFERENCE, grid));
            double worst = 0;
            for (uint32_t k = 0; k <= nv; k += nv > 8 ? 5 : 1)
                for (uint32_t i = 0; i <= nu; i += nu > 8 ? 5 : 1) {
                    double q[3];
                    geo_patch_evaluate(ex, p, (double)i / nu, (double)k / nv, q, NULL);
                    for (int d = 0; d < 3; d++)
                        worst = fmax(worst, fabs(q[d] - grid[((size_t)k * (nu + 1) + i) * 3 + d]));
                }
            if (worst > 2e-6 * extent)
                fail_msg("%u x %u, patch %u: deviation %g > 2e-6 * %g", nu, nv, p, worst, extent);
        }
        free(grid);
    }
    geo_patch_set_destroy(ex);
}

/* A shared edge comes out bit-identical whichever way the neighbour runs
 * along it: as its u = 0 column, reversed, or as its v = 0 row (transposed
 * control net), for every method and for unequal step counts. */
static void test_grid_shared_edge_bits(void **state)
{
    (void)state;
    geo_patch_set *ex;
    assert_geo_ok(geo_patch_set_example(NULL, &ex));
    /* patches 0 and 2 share patch 0's u = 1 column and patch 2's u = 0 column */
    geo_patch_set *nb;
    assert_geo_ok(geo_patch_set_create(NULL, 4, &nb));
    for (int variant = 0; variant < 4; variant++)
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                /* transposed: P_ij from P_ji; reversed along the edge: j -> 3 - j */
                int ti = variant & 2 ? j : i, tj = variant & 2 ? i : j;
                int src_i = ti, src_j = variant & 1 ? 3 - tj : tj;
                memcpy(nb->control + ((size_t)variant * 16 + i * 4 + j) * 3, ex->control + (2 * 16 + src_i * 4 + src_j) * 3,
                       3 * sizeof(double));
            }
    const geo_eval_method methods[] = {GEO_EVAL_FORWARD_DIFFERENCE, GEO_EVAL_CASTELJAU, GEO_EVAL_BERNSTEIN,
                                       GEO_EVAL_HORNER};
    const uint32_t shapes[3][2] = {{5, 7}, {9, 9}, {3, 130}};
    for (int mi = 0; mi < 4; mi++)
        for (int si = 0; si < 3; si++) {
            uint32_t nu = shapes[si][0], nv = shapes[si][1];
            float *a = malloc((size_t)(nu + 1) * (nv + 1) * 12), *b = malloc((size_t)(nu + 1) * (nv + 1) * 12);
            assert_geo_ok(geo_patch_grid(ex, 0, nu, nv, methods[mi], a));
            for (int variant = 0; variant < 4; variant++) {
                bool transposed = variant & 2, reversed = variant & 1;
                /* the neighbour's steps along the shared edge must match: nv */
                uint32_t bu = transposed ? nv : nu, bv = transposed ? nu : nv;
                assert_geo_ok(geo_patch_grid(nb, (uint32_t)variant, bu, bv, methods[mi], b));
                for (uint32_t k = 0; k <= nv; k++) {
                    const float *pa = a + ((size_t)k * (nu + 1) + nu) * 3;
                    uint32_t t = reversed ? nv - k : k;
                    const float *pb = transposed ? b + (size_t)t * 3 : b + (size_t)t * (bu + 1) * 3;
                    if (memcmp(pa, pb, 3 * sizeof(float)) != 0)
                        fail_msg("method %d, %u x %u, variant %d, point %u: (%.9g %.9g %.9g) vs (%.9g %.9g %.9g)", mi,
                                 nu, nv, variant, k, pa[0], pa[1], pa[2], pb[0], pb[1], pb[2]);
                }
            }
            free(a);
            free(b);
        }
    geo_patch_set_destroy(nb);
    geo_patch_set_destroy(ex);
}

/* A batch of patches through one call gives each patch's own grid bits
 * (per-call tables are shared, nothing else), and a batch past the end fails. */
static void test_grids_batch(void **state)
{
    (void)state;
    geo_patch_set *ex;
    assert_geo_ok(geo_patch_set_example(NULL, &ex));
    const uint32_t shapes[3][2] = {{8, 8}, {5, 11}, {300, 2}};
    for (int si = 0; si < 3; si++) {
        uint32_t nu = shapes[si][0], nv = shapes[si][1];
        size_t per = (size_t)(nu + 1) * (nv + 1) * 3;
        float *all = malloc(per * ex->patch_count * sizeof(float)), *one = malloc(per * sizeof(float));
        assert_geo_ok(geo_patch_grids(ex, 0, ex->patch_count, nu, nv, GEO_EVAL_FORWARD_DIFFERENCE, all));
        for (uint32_t p = 0; p < ex->patch_count; p++) {
            assert_geo_ok(geo_patch_grid(ex, p, nu, nv, GEO_EVAL_FORWARD_DIFFERENCE, one));
            assert_memory_equal(all + per * p, one, per * sizeof(float));
            /* and each point is on the patch */
            for (size_t g = 0; g < per / 3; g++) {
                double q[3];
                geo_patch_evaluate(ex, p, (double)(g % (nu + 1)) / nu, (double)(g / (nu + 1)) / nv, q, NULL);
                for (int d = 0; d < 3; d++)
                    assert_true(fabs(q[d] - one[g * 3 + d]) < 1e-5);
            }
        }
        free(all);
        free(one);
    }
    float dummy[27];
    assert_int_equal(geo_patch_grids(ex, 1, ex->patch_count, 2, 2, GEO_EVAL_FORWARD_DIFFERENCE, dummy),
                     GEO_ERR_INVALID_ARGUMENT);
    geo_patch_set_destroy(ex);
}

static void test_example_watertight(void **state)
{
    (void)state;
    geo_patch_set *ex;
    assert_geo_ok(geo_patch_set_example(NULL, &ex));
    const uint32_t N = 9;
    geo_tessellate_options o = geo_tessellate_options_default();
    o.level = N;
    geo_mesh *m;
    assert_geo_ok(geo_patch_set_tessellate(ex, &o, &m, NULL));
    /* A 2x2 sheet of N x N grids welds into one (2N+1)^2 grid. */
    assert_int_equal(m->vertex_count, (2 * N + 1) * (2 * N + 1));
    assert_int_equal(m->face_count, 4 * N * N * 2);
    edge_counts e = count_edges(m, NULL, NULL);
    assert_int_equal(e.boundary, 8 * N);
    assert_int_equal(e.nonmanifold, 0);
    assert_int_equal(e.inconsistent, 0);
    geo_mesh_destroy(m);

    /* Unwelded, the shared border points are still bit-identical: the
     * distinct positions are exactly those of the welded grid. */
    o.no_weld = true;
    assert_geo_ok(geo_patch_set_tessellate(ex, &o, &m, NULL));
    assert_int_equal(m->vertex_count, 4 * (N + 1) * (N + 1));
    uint64_t *keys = malloc(m->vertex_count * sizeof *keys * 2);
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        uint32_t b[3];
        memcpy(b, m->positions + v * 3, sizeof b);
        keys[v] = ((uint64_t)b[0] << 32 | b[1]) ^ ((uint64_t)b[2] * 0x9e3779b97f4a7c15ull);
    }
    qsort(keys, m->vertex_count, sizeof *keys, cmp_u64);
    uint32_t distinct = 0;
    for (uint32_t v = 0; v < m->vertex_count; v++)
        distinct += v == 0 || keys[v] != keys[v - 1];
    assert_int_equal(distinct, (2 * N + 1) * (2 * N + 1));
    free(keys);
    geo_mesh_destroy(m);
    geo_patch_set_destroy(ex);
}

/* The acceptance test: the teapot body (rim, body, bottom) has 0
 * non-manifold edges and only its true boundary, the rim's 4 curves. */
static void test_teapot_watertight(void **state)
{
    (void)state;
    geo_patch_set *tp = read_shared("patches/teapot");
    if (!tp)
        skip();
    const uint32_t body[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 28, 29, 30, 31};
    geo_patch_set *bs = subset(tp, body, 16);
    const uint32_t levels[] = {1, 2, 8, 33};
    for (int li = 0; li < 4; li++) {
        uint32_t N = levels[li];
        geo_tessellate_options o = geo_tessellate_options_default();
        o.level = N;
        geo_mesh *m;
        geo_tessellate_stats st;
        assert_geo_ok(geo_patch_set_tessellate(bs, &o, &m, &st));
        edge_counts e = count_edges(m, NULL, NULL);
        assert_int_equal(e.nonmanifold, 0);
        assert_int_equal(e.boundary, 4 * N);
        geo_mesh_report rep;
        if (geo_mesh_validate(m, &rep) == GEO_OK) {
            assert_int_equal(rep.nonmanifold_edges, 0);
            assert_int_equal(rep.boundary_edges, 4 * N);
        }
        /* the bottom's centre collapses a row: degenerate normals found and handled */
        assert_true(st.degenerate_normals > 0);
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            const float *n = m->normals + v * 3;
            assert_true(fabs(sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) - 1) < 1e-5);
        }
        geo_mesh_destroy(m);

        /* Flipped, the body's normals point away from its axis and agree with the winding. */
        o.flip = true;
        assert_geo_ok(geo_patch_set_tessellate(bs, &o, &m, &st));
        o.flip = false;
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            const float *p = m->positions + v * 3, *n = m->normals + v * 3;
            if (p[2] > 0.3f && p[2] < 2.2f)
                assert_true(p[0] * n[0] + p[1] * n[1] > 0);
        }
        for (uint32_t f = 0; f < m->face_count; f++) {
            const uint32_t *c = geo_mesh_face(m, f);
            const float *a = m->positions + c[0] * 3, *b = m->positions + c[1] * 3, *d = m->positions + c[2] * 3;
            double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
            double fn[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
            double n[3] = {0, 0, 0};
            for (int k = 0; k < 3; k++)
                for (int d = 0; d < 3; d++)
                    n[d] += m->normals[c[k] * 3 + d];
            if (N >= 8)
                assert_true(fn[0] * n[0] + fn[1] * n[1] + fn[2] * n[2] > 0);
        }
        assert_int_equal(count_edges(m, NULL, NULL).inconsistent, 0);
        geo_mesh_destroy(m);

        /* Whole teapot: the 16 true boundary curves (rim, lid edge, handle and
         * spout ends). At level 1 the handle and spout tubes flatten (their two
         * halves share all four corners), so start at 2. */
        if (N == 1)
            continue;
        assert_geo_ok(geo_patch_set_tessellate(tp, &o, &m, &st));
        e = count_edges(m, NULL, NULL);
        assert_int_equal(e.nonmanifold, 0);
        assert_int_equal(e.boundary, 16 * N);
        /* The lid's top point (0, 0, 3.15) is one vertex with a vertical normal. */
        uint32_t found = 0;
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            const float *p = m->positions + v * 3;
            if (p[0] == 0 && p[1] == 0 && p[2] == 3.15f) {
                found++;
                assert_true(fabs(fabs(m->normals[v * 3 + 2]) - 1) < 1e-4);
            }
        }
        assert_int_equal(found, 1);
        geo_mesh_destroy(m);
    }
    geo_patch_set_destroy(bs);
    geo_patch_set_destroy(tp);
}

/* Positions by their bits (x, y, z), for sorting and exact lookups. */
typedef struct bit_point {
    uint32_t b[3];
    uint32_t vertex;
} bit_point;

static int cmp_bit_point(const void *a, const void *b)
{
    const bit_point *x = a, *y = b;
    for (int d = 0; d < 3; d++)
        if (x->b[d] != y->b[d])
            return x->b[d] < y->b[d] ? -1 : 1;
    return 0;
}

static bit_point *sorted_points(const geo_mesh *m)
{
    bit_point *p = malloc(m->vertex_count * sizeof *p);
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        memcpy(p[v].b, m->positions + v * 3, sizeof p[v].b);
        p[v].vertex = v;
    }
    qsort(p, m->vertex_count, sizeof *p, cmp_bit_point);
    return p;
}

/* The welded teapot against its unwelded grids, checked without the
 * tessellator's own bookkeeping: the welded vertices are exactly the
 * distinct bit patterns of the unwelded points (so V = patches (N+1)^2 minus
 * the duplicates on shared edges and collapsed corners, every welded copy
 * bit-identical), each unwelded point lies within 2e-6 of the extent of the
 * direct evaluation at its (u, v), normals inside a patch agree with the
 * direct ones and border normals (averaged) are unit length, faces cover
 * every cell, and a second run gives the same bytes. */
static void test_teapot_weld_matches_grids(void **state)
{
    (void)state;
    geo_patch_set *tp = read_shared("patches/teapot");
    if (!tp)
        skip();
    double extent = set_extent(tp);
    const uint32_t levels[] = {3, 16, 41};
    for (int li = 0; li < 3; li++) {
        uint32_t N = levels[li], per = (N + 1) * (N + 1);
        geo_tessellate_options o = geo_tessellate_options_default();
        o.level = N;
        o.no_weld = true;
        o.uvs = true;
        geo_mesh *u, *w, *w2;
        geo_tessellate_stats su, sw;
        assert_geo_ok(geo_patch_set_tessellate(tp, &o, &u, &su));
        assert_int_equal(u->vertex_count, tp->patch_count * per);
        o.no_weld = false;
        assert_geo_ok(geo_patch_set_tessellate(tp, &o, &w, &sw));
        assert_geo_ok(geo_patch_set_tessellate(tp, &o, &w2, NULL));

        bit_point *pu = sorted_points(u), *pw = sorted_points(w);
        uint32_t distinct = 0;
        for (uint32_t v = 0; v < u->vertex_count; v++)
            if (v == 0 || cmp_bit_point(&pu[v - 1], &pu[v]) != 0)
                pu[distinct++] = pu[v];
        assert_int_equal(w->vertex_count, distinct);
        for (uint32_t v = 0; v < distinct; v++)
            assert_int_equal(cmp_bit_point(&pu[v], &pw[v]), 0);
        free(pu);

        double worst = 0, worst_n = 0;
        for (uint32_t v = 0; v < u->vertex_count; v++) {
            double q[3], n[3];
            geo_patch_evaluate(tp, v / per, u->uvs[v * 2], u->uvs[v * 2 + 1], q, n);
            for (int d = 0; d < 3; d++)
                worst = fmax(worst, fabs(q[d] - u->positions[v * 3 + d]));
            bit_point key;
            memcpy(key.b, u->positions + v * 3, sizeof key.b);
            const bit_point *hit = bsearch(&key, pw, w->vertex_count, sizeof *pw, cmp_bit_point);
            assert_non_null(hit);
            const float *nw = w->normals + hit->vertex * 3;
            /* inside a patch a vertex is that patch's alone; on a border its
             * normal is the average over the patches meeting there */
            bool inside = u->uvs[v * 2] > 0 && u->uvs[v * 2] < 1 && u->uvs[v * 2 + 1] > 0 && u->uvs[v * 2 + 1] < 1;
            for (int d = 0; d < 3 && inside; d++)
                worst_n = fmax(worst_n, fabs(n[d] - nw[d]));
            if (!inside)
                assert_true(fabs(sqrt(nw[0] * nw[0] + nw[1] * nw[1] + nw[2] * nw[2]) - 1) < 1e-5);
        }
        free(pw);
        if (worst > 2e-6 * extent)
            fail_msg("level %u: deviation %g > 2e-6 * %g", N, worst, extent);
        if (worst_n > 1e-4)
            fail_msg("level %u: a normal is %g away from the direct one", N, worst_n);

        /* every cell is two triangles, less the halves a collapsed edge removes */
        assert_int_equal(w->face_count + sw.degenerate_faces_dropped, 2 * tp->patch_count * N * N);
        assert_int_equal(u->face_count, 2 * tp->patch_count * N * N);
        assert_int_equal(su.degenerate_faces_dropped, 0);

        assert_int_equal(w2->vertex_count, w->vertex_count);
        assert_int_equal(w2->face_count, w->face_count);
        assert_memory_equal(w2->positions, w->positions, (size_t)w->vertex_count * 12);
        assert_memory_equal(w2->normals, w->normals, (size_t)w->vertex_count * 12);
        assert_memory_equal(w2->uvs, w->uvs, (size_t)w->vertex_count * 8);
        assert_memory_equal(w2->indices, w->indices, (size_t)w->face_offsets[w->face_count] * 4);
        geo_mesh_destroy(u);
        geo_mesh_destroy(w);
        geo_mesh_destroy(w2);
    }
    geo_patch_set_destroy(tp);
}

/* Adaptive: every triangle is within tolerance of the surface (checked by
 * sampling in parameter space), and the result stays watertight. */
static void test_adaptive(void **state)
{
    (void)state;
    geo_patch_set *ex;
    assert_geo_ok(geo_patch_set_example(NULL, &ex));
    const double tol = 2e-3;
    for (uint32_t p = 0; p < ex->patch_count; p++) {
        geo_patch_set *one = subset(ex, &p, 1);
        geo_tessellate_options o = geo_tessellate_options_default();
        o.tolerance = tol;
        o.uvs = true;
        geo_mesh *m;
        geo_tessellate_stats st;
        assert_geo_ok(geo_patch_set_tessellate(one, &o, &m, &st));
        assert_true(st.max_steps > 1);
        double worst = 0;
        for (uint32_t f = 0; f < m->face_count; f++) {
            const uint32_t *c = geo_mesh_face(m, f);
            for (int s = 1; s < 10; s++)
                for (int t = 1; s + t < 10; t++) {
                    double w[3] = {s / 10.0, t / 10.0, 1 - s / 10.0 - t / 10.0}, uv[2] = {0, 0}, lin[3] = {0, 0, 0};
                    for (int k = 0; k < 3; k++) {
                        for (int d = 0; d < 2; d++)
                            uv[d] += w[k] * m->uvs[c[k] * 2 + d];
                        for (int d = 0; d < 3; d++)
                            lin[d] += w[k] * m->positions[c[k] * 3 + d];
                    }
                    double surf[3];
                    geo_patch_evaluate(one, 0, uv[0], uv[1], surf, NULL);
                    double dd = sqrt((surf[0] - lin[0]) * (surf[0] - lin[0]) + (surf[1] - lin[1]) * (surf[1] - lin[1]) +
                                     (surf[2] - lin[2]) * (surf[2] - lin[2]));
                    worst = fmax(worst, dd);
                }
        }
        if (worst > tol)
            fail_msg("patch %u: deviation %g > tolerance %g", p, worst, tol);
        geo_mesh_destroy(m);
        geo_patch_set_destroy(one);
    }
    /* All four: different step demands are unified along shared edges, so
     * the only boundary is the outer square. */
    geo_tessellate_options o = geo_tessellate_options_default();
    o.tolerance = tol;
    geo_mesh *m;
    geo_tessellate_stats st;
    assert_geo_ok(geo_patch_set_tessellate(ex, &o, &m, &st));
    uint64_t *bnd;
    size_t nb;
    edge_counts e = count_edges(m, &bnd, &nb);
    assert_int_equal(e.nonmanifold, 0);
    for (size_t i = 0; i < nb; i++) {
        uint32_t v[2] = {(uint32_t)(bnd[i] >> 32), (uint32_t)bnd[i]};
        for (int k = 0; k < 2; k++) {
            const float *q = m->positions + v[k] * 3;
            assert_true(q[0] == 0 || q[0] == 3 || q[1] == 0 || q[1] == 3);
        }
    }
    free(bnd);
    geo_mesh_destroy(m);
    geo_patch_set_destroy(ex);

    geo_patch_set *tp = read_shared("patches/teapot");
    if (!tp)
        return;
    o.tolerance = 1e-3;
    assert_geo_ok(geo_patch_set_tessellate(tp, &o, &m, &st));
    e = count_edges(m, NULL, NULL);
    assert_int_equal(e.nonmanifold, 0);
    assert_true(st.min_steps < st.max_steps);
    geo_mesh_destroy(m);
    geo_patch_set_destroy(tp);
}

static geo_status read_text(const char *text, geo_patch_set **out)
{
    return geo_patch_set_read_memory(text, strlen(text), "t.bpt", NULL, out);
}

static char *bpt_text(int patches_declared, int patches, int points_in_last, const char *degree, const char *poison)
{
    char *buf = malloc(1 << 16);
    size_t n = (size_t)sprintf(buf, "%d\n", patches_declared);
    for (int p = 0; p < patches; p++) {
        n += (size_t)sprintf(buf + n, "%s\n", degree);
        int pts = p == patches - 1 ? points_in_last : 16;
        for (int k = 0; k < pts; k++)
            n += (size_t)sprintf(buf + n, "%d %d %s\n", k / 4, k % 4, p == 0 && k == 5 && poison ? poison : "0.5");
    }
    return buf;
}

/* The memory estimates: refused before allocating, the figures in the
 * message, and a limit at the estimate produces the mesh. */
static void test_memory_limit(void **state)
{
    (void)state;
    char buf[32];
    assert_string_equal(geo_count_text(0, buf, sizeof buf), "0");
    assert_string_equal(geo_count_text(999, buf, sizeof buf), "999");
    assert_string_equal(geo_count_text(1000, buf, sizeof buf), "1,000");
    assert_string_equal(geo_count_text(256000000, buf, sizeof buf), "256,000,000");
    assert_string_equal(geo_count_text(UINT64_MAX - 1, buf, sizeof buf), "18,446,744,073,709,551,614");
    assert_string_equal(geo_count_text(UINT64_MAX, buf, sizeof buf), "more than 1.8e19");
    assert_string_equal(geo_bytes_text(512, buf, sizeof buf), "512 bytes");
    assert_string_equal(geo_bytes_text(3u << 20, buf, sizeof buf), "3.0 MiB");
    assert_string_equal(geo_bytes_text((uint64_t)123 << 30, buf, sizeof buf), "123 GiB");
    assert_string_equal(geo_bytes_text(UINT64_MAX, buf, sizeof buf), "more than 16 EiB");
    assert_int_equal(geo_check_memory(GEO_MEMORY_LIMIT_DEFAULT, 0, "x"), GEO_OK);
    assert_int_equal(geo_check_memory(GEO_MEMORY_LIMIT_DEFAULT + 1, 0, "%d things", 7), GEO_ERR_LIMIT);
    assert_string_equal(geo_last_error(), "7 things (~1.0 GiB), over the memory limit of 1024 MiB");

    geo_patch_set *ex;
    assert_geo_ok(geo_patch_set_example(NULL, &ex));
    geo_tessellate_options o = geo_tessellate_options_default();
    o.level = 64;
    o.memory_limit = 1u << 20;
    geo_mesh *m = NULL;
    assert_int_equal(geo_patch_set_tessellate(ex, &o, &m, NULL), GEO_ERR_LIMIT);
    assert_null(m);
    assert_non_null(strstr(geo_last_error(), "level 64 on 4 patches would make 16,900 vertices and 32,768 triangles"));
    assert_non_null(strstr(geo_last_error(), "over the memory limit of 1 MiB"));
    /* a saturated estimate is still refused, never wrapped round to a small one */
    o.level = UINT32_MAX - 1;
    o.memory_limit = UINT64_MAX - 1;
    assert_int_equal(geo_patch_set_tessellate(ex, &o, &m, NULL), GEO_ERR_LIMIT);
    assert_non_null(strstr(geo_last_error(), "more than 16 EiB"));
    o.level = 64;
    o.memory_limit = 2u << 20;
    assert_geo_ok(geo_patch_set_tessellate(ex, &o, &m, NULL));
    geo_mesh_destroy(m);
    o.level = 0;
    o.tolerance = 1e-9; /* adaptive: planned, then refused */
    o.memory_limit = 1u << 20;
    assert_int_equal(geo_patch_set_tessellate(ex, &o, &m, NULL), GEO_ERR_LIMIT);
    assert_non_null(strstr(geo_last_error(), "tolerance 1e-09 on 4 patches"));
    geo_patch_set_destroy(ex);
}

static void test_bad_input(void **state)
{
    (void)state;
    geo_patch_set *s = NULL;
    char *t = bpt_text(2, 2, 16, "3 3", NULL);
    assert_geo_ok(read_text(t, &s));
    assert_int_equal(s->patch_count, 2);
    geo_patch_set_destroy(s);
    free(t);

    t = bpt_text(2, 2, 15, "3 3", NULL); /* a point missing */
    assert_int_equal(read_text(t, &s), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "t.bpt:"));
    assert_non_null(strstr(geo_last_error(), "15 found"));
    free(t);
    t = bpt_text(3, 2, 16, "3 3", NULL); /* fewer patches than declared */
    assert_int_equal(read_text(t, &s), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "3 patches declared, 2 found"));
    free(t);
    t = bpt_text(1, 2, 16, "3 3", NULL); /* more */
    assert_int_equal(read_text(t, &s), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "t.bpt:19:"));
    free(t);
    t = bpt_text(1, 1, 16, "3 3", "nan"); /* NaN on line 8 */
    assert_int_equal(read_text(t, &s), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "t.bpt:8:"));
    free(t);
    t = bpt_text(1, 1, 16, "3 3", "1e999"); /* overflow */
    assert_int_equal(read_text(t, &s), GEO_ERR_INVALID_DATA);
    free(t);
    t = bpt_text(1, 1, 16, "3 2", NULL);
    assert_int_equal(read_text(t, &s), GEO_ERR_UNSUPPORTED);
    assert_non_null(strstr(geo_last_error(), "t.bpt:2:"));
    free(t);
    /* A lying header is refused before allocating for it. */
    assert_int_equal(read_text("4000000000\n3 3\n", &s), GEO_ERR_INVALID_DATA);
    assert_int_equal(read_text("99999\n3 3\n0 0 0\n", &s), GEO_ERR_INVALID_DATA);
    assert_int_equal(read_text("-1\n", &s), GEO_ERR_INVALID_DATA);
    assert_int_equal(read_text("", &s), GEO_ERR_INVALID_DATA);
    /* Newell format: index out of range, 0-based index, wrong field count. */
    const char *newell_ok = "1\n1,2,3,4,1,2,3,4,1,2,3,4,1,2,3,4\n4\n0,0,0\n1,0,0\n0,1,0\n1,1,1\n";
    assert_geo_ok(read_text(newell_ok, &s));
    assert_int_equal(s->patch_count, 1);
    assert_true(s->control[3 * 3 + 2] == 1.0);
    geo_patch_set_destroy(s);
    assert_int_equal(read_text("1\n1,2,3,4,1,2,3,4,1,2,3,4,1,2,3,5\n4\n0,0,0\n1,0,0\n0,1,0\n1,1,1\n", &s),
                     GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "t.bpt:2: index 5 out of range"));
    assert_int_equal(read_text("1\n0,2,3,4,1,2,3,4,1,2,3,4,1,2,3,4\n4\n0,0,0\n1,0,0\n0,1,0\n1,1,1\n", &s),
                     GEO_ERR_INVALID_DATA);
    assert_int_equal(read_text("1\n1,2,3,4,1,2,3,4,1,2,3,4,1,2,3\n4\n0,0,0\n1,0,0\n0,1,0\n1,1,1\n", &s),
                     GEO_ERR_INVALID_DATA);
    assert_int_equal(read_text("1\n1,2,3,4,1,2,3,4,1,2,3,4,1,2,3,4\n4\n0,0,0\n1,0,0\n0,1,0\n", &s),
                     GEO_ERR_INVALID_DATA);

    /* Level 0 and huge levels fail before allocating, with the estimate. */
    geo_patch_set *ex;
    assert_geo_ok(geo_patch_set_example(NULL, &ex));
    geo_tessellate_options o = geo_tessellate_options_default();
    geo_mesh *m = NULL;
    assert_int_equal(geo_patch_set_tessellate(ex, &o, &m, NULL), GEO_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(geo_last_error(), "level"));
    o.level = 1u << 20;
    assert_int_equal(geo_patch_set_tessellate(ex, &o, &m, NULL), GEO_ERR_LIMIT);
    assert_non_null(strstr(geo_last_error(), "4,398,054,899,716 vertices"));
    o.level = 100;
    o.max_vertices = 1000;
    assert_int_equal(geo_patch_set_tessellate(ex, &o, &m, NULL), GEO_ERR_LIMIT);
    o.max_vertices = 0;
    o.level = 0;
    o.tolerance = 1e-9; /* an absurd tolerance is capped per direction by level */
    o.level = 16;
    geo_tessellate_stats st;
    assert_geo_ok(geo_patch_set_tessellate(ex, &o, &m, &st));
    assert_int_equal(st.max_steps, 16);
    geo_mesh_destroy(m);
    o.level = 0;
    o.tolerance = NAN;
    assert_int_equal(geo_patch_set_tessellate(ex, &o, &m, NULL), GEO_ERR_INVALID_ARGUMENT);
    assert_null(m);
    geo_patch_set_destroy(ex);
}

static void test_bpt_roundtrip(void **state)
{
    (void)state;
    geo_patch_set *ex, *back;
    assert_geo_ok(geo_patch_set_example(NULL, &ex));
    char path[4096];
    test_tmp_path("roundtrip.bpt", path, sizeof path);
    assert_geo_ok(geo_patch_set_write_bpt(path, ex));
    assert_geo_ok(geo_patch_set_read(path, NULL, &back));
    assert_int_equal(back->patch_count, ex->patch_count);
    for (size_t i = 0; i < (size_t)ex->patch_count * 48; i++)
        assert_true((float)back->control[i] == (float)ex->control[i]);
    geo_patch_set_destroy(ex);
    geo_patch_set_destroy(back);
}

/* ---- PN triangles ---------------------------------------------------------------- */

static geo_mesh *octahedron(bool separate)
{
    static const float v[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    static const uint32_t f[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                     {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    if (separate) { /* every triangle its own vertices: must still come out watertight */
        for (int t = 0; t < 8; t++) {
            uint32_t c[3];
            for (int k = 0; k < 3; k++) {
                const float *p = v[f[t][k]];
                assert_geo_ok(geo_mesh_add_vertex(m, p[0], p[1], p[2], &c[k]));
            }
            assert_geo_ok(geo_mesh_add_face(m, c, 3));
        }
    } else {
        for (int i = 0; i < 6; i++)
            assert_geo_ok(geo_mesh_add_vertex(m, v[i][0], v[i][1], v[i][2], NULL));
        assert_geo_ok(geo_mesh_add_faces(m, &f[0][0], 8, 3));
    }
    assert_geo_ok(geo_mesh_enable_attributes(m, GEO_ATTR_NORMAL));
    memcpy(m->normals, m->positions, (size_t)m->vertex_count * 12); /* the sphere's normals */
    return m;
}

/* With the corner normals of a flat triangle, the PN patch is that triangle
 * with its linear parameterisation: b(u,v) = w P1 + u P2 + v P3. This pins
 * the b201 term the book misprints (a second b210 there breaks it). */
/* core.h's promise: a patch set created with an allocator has its reading
 * scratch, its tessellations (scratch and output mesh) and the PN
 * tessellation of such a mesh all go through it, every block freed with the
 * size it was allocated with. */
static void test_allocator_everywhere(void **state)
{
    (void)state;
    test_tracking t;
    geo_allocator a = test_tracking_allocator(&t);
    /* one bicubic patch in Newell's indexed format, the indices reversed */
    char text[2048];
    int len = snprintf(text, sizeof text, "1\n");
    for (int k = 16; k >= 1; k--)
        len += snprintf(text + len, sizeof text - (size_t)len, "%d%s", k, k > 1 ? "," : "\n");
    len += snprintf(text + len, sizeof text - (size_t)len, "16\n");
    for (int k = 0; k < 16; k++)
        len += snprintf(text + len, sizeof text - (size_t)len, "%d,%d,%g\n", k / 4, k % 4, 0.1 * (k % 5));
    geo_patch_set *newell, *example;
    long long before = t.allocations;
    assert_geo_ok(geo_patch_set_read_memory(text, (size_t)len, "one.teaset", &a, &newell));
    assert_true(t.allocations >= before + 5); /* the set, its control points and the reader's three arrays */
    assert_geo_ok(geo_patch_set_example(&a, &example));
    const geo_eval_method methods[] = {GEO_EVAL_FORWARD_DIFFERENCE, GEO_EVAL_HORNER, GEO_EVAL_CASTELJAU};
    for (int variant = 0; variant < 5; variant++) {
        geo_tessellate_options o = geo_tessellate_options_default();
        o.level = 6;
        o.method = methods[variant % 3];
        o.uvs = variant == 1;
        o.quads = variant == 2;
        o.no_weld = variant == 3;
        o.tolerance = variant == 4 ? 0.01 : 0;
        geo_mesh *m, *pn;
        before = t.allocations;
        assert_geo_ok(geo_patch_set_tessellate(variant % 2 ? newell : example, &o, &m, NULL));
        assert_ptr_equal(m->allocator, &a);
        assert_true(t.allocations > before + 5);
        geo_pn_options po = geo_pn_options_default();
        po.level = 2;
        before = t.allocations;
        assert_geo_ok(geo_pn_tessellate(m, &po, &pn, NULL));
        assert_ptr_equal(pn->allocator, &a);
        assert_true(t.allocations > before + 5);
        geo_mesh_destroy(pn);
        geo_mesh_destroy(m);
    }
    geo_patch_set_destroy(newell);
    geo_patch_set_destroy(example);
    assert_int_equal(t.blocks, 0);
    assert_int_equal(t.live_bytes, 0);
    assert_int_equal(t.mismatches, 0);
}

static void test_pn_flat(void **state)
{
    (void)state;
    const float p[9] = {0.5f, 0.2f, 1, 3, 0.7f, 2, 1.1f, 2.9f, -0.5f};
    double e1[3] = {p[3] - p[0], p[4] - p[1], p[5] - p[2]}, e2[3] = {p[6] - p[0], p[7] - p[1], p[8] - p[2]};
    float nf[3] = {(float)(e1[1] * e2[2] - e1[2] * e2[1]), (float)(e1[2] * e2[0] - e1[0] * e2[2]),
                   (float)(e1[0] * e2[1] - e1[1] * e2[0])};
    float n[9];
    for (int k = 0; k < 9; k++)
        n[k] = nf[k % 3];
    geo_pn_triangle t;
    geo_pn_control_points(p, n, &t);
    for (int i = 0; i <= 10; i++)
        for (int j = 0; i + j <= 10; j++) {
            double u = i / 10.0, v = j / 10.0, w = 1 - u - v, pos[3], nrm[3];
            geo_pn_evaluate(&t, u, v, pos, nrm);
            for (int d = 0; d < 3; d++) {
                assert_true(fabs(pos[d] - (w * p[d] + u * p[3 + d] + v * p[6 + d])) < 1e-5);
            }
            double len = sqrt((double)nf[0] * nf[0] + (double)nf[1] * nf[1] + (double)nf[2] * nf[2]);
            for (int d = 0; d < 3; d++)
                assert_true(fabs(nrm[d] - nf[d] / len) < 1e-6);
        }

    /* A flat mesh (a 4x4 grid of quads at z = 1, fan-triangulated) stays exactly flat. */
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (int y = 0; y <= 4; y++)
        for (int x = 0; x <= 4; x++)
            assert_geo_ok(geo_mesh_add_vertex(m, (float)x + 0.1f * (float)(y % 2), (float)y, 1, NULL));
    for (int y = 0; y < 4; y++)
        for (int x = 0; x < 4; x++) {
            uint32_t q[4] = {(uint32_t)(y * 5 + x), (uint32_t)(y * 5 + x + 1), (uint32_t)((y + 1) * 5 + x + 1),
                             (uint32_t)((y + 1) * 5 + x)};
            assert_geo_ok(geo_mesh_add_face(m, q, 4));
        }
    geo_pn_options o = geo_pn_options_default();
    o.level = 7;
    geo_mesh *out;
    geo_pn_stats st;
    assert_geo_ok(geo_pn_tessellate(m, &o, &out, &st));
    assert_int_equal(st.triangles_in, 32);
    for (uint32_t v = 0; v < out->vertex_count; v++) {
        assert_true(out->positions[v * 3 + 2] == 1.0f);
        assert_true(fabs(out->normals[v * 3 + 2] - 1) < 1e-6);
    }
    assert_true(fabs(geo_mesh_area(out) - geo_mesh_area(m)) < 1e-4);
    edge_counts e = count_edges(out, NULL, NULL);
    assert_int_equal(e.nonmanifold, 0);
    assert_int_equal(e.boundary, 16 * 7);
    geo_mesh_destroy(out);
    geo_mesh_destroy(m);
}

/* The octahedron with the sphere's normals: PN approximates the unit sphere
 * far better than the flat subdivision at the same level, and comes out
 * closed and watertight, also from unshared per-triangle vertices. */
static void test_pn_octahedron(void **state)
{
    (void)state;
    for (int separate = 0; separate < 2; separate++) {
        geo_mesh *oct = octahedron(separate);
        geo_pn_options o = geo_pn_options_default();
        o.level = 8;
        geo_mesh *out;
        assert_geo_ok(geo_pn_tessellate(oct, &o, &out, NULL));
        double pn_err = 0, normal_err = 0, pn_sq = 0;
        for (uint32_t v = 0; v < out->vertex_count; v++) {
            const float *p = out->positions + v * 3, *n = out->normals + v * 3;
            double r = sqrt((double)p[0] * p[0] + (double)p[1] * p[1] + (double)p[2] * p[2]);
            pn_err = fmax(pn_err, fabs(r - 1));
            pn_sq += (r - 1) * (r - 1);
            normal_err = fmax(normal_err, acos(fmin(1, (p[0] * n[0] + p[1] * n[1] + p[2] * n[2]) / r)));
        }
        /* The flat (linear) subdivision at the same level, over one face (all are alike). */
        double flat_err = 0, flat_sq = 0;
        uint32_t flat_n = 0;
        for (int i = 0; i <= 8; i++)
            for (int j = 0; i + j <= 8; j++, flat_n++) {
                double u = i / 8.0, w = j / 8.0, x = 1 - u - w, r = sqrt(u * u + w * w + x * x);
                flat_err = fmax(flat_err, fabs(r - 1));
                flat_sq += (r - 1) * (r - 1);
            }
        double pn_rms = sqrt(pn_sq / out->vertex_count), flat_rms = sqrt(flat_sq / flat_n);
        print_message("octahedron -> sphere at level 8: PN max %.4f rms %.4f, flat max %.4f rms %.4f, PN normals %.4f rad\n",
                      pn_err, pn_rms, flat_err, flat_rms, normal_err);
        assert_true(pn_err < 0.6 * flat_err);
        assert_true(pn_rms < 0.6 * flat_rms);
        assert_true(normal_err < 0.1);
        assert_int_equal(out->vertex_count, 4 * 8 * 8 + 2); /* V = F/2 + 2 for a closed triangle mesh */
        edge_counts e = count_edges(out, NULL, NULL);
        assert_int_equal(e.boundary, 0);
        assert_int_equal(e.nonmanifold, 0);
        assert_int_equal(e.inconsistent, 0);
        geo_mesh_report rep;
        assert_geo_ok(geo_mesh_validate(out, &rep));
        assert_true(rep.closed && rep.manifold && rep.oriented);
        assert_int_equal(rep.euler, 2);
        geo_mesh_destroy(out);
        geo_mesh_destroy(oct);
    }
}

/* An S-shaped edge (parallel end normals, tilted edge): the quadratic normal
 * field follows the inflection that linear interpolation cannot see. */
static void test_pn_quadratic_normals(void **state)
{
    (void)state;
    const float p[9] = {0, 0, 0, 1, 0, 1, 0, 1, 0};
    const float n[9] = {0, 0, 1, 0, 0, 1, 0, 0, 1};
    geo_pn_triangle t;
    geo_pn_control_points(p, n, &t);
    double err_quad = 0, err_lin = 0;
    for (int i = 1; i < 20; i++)
        for (int j = 1; i + j < 20; j++) {
            double u = i / 20.0, v = j / 20.0, pos[3], nq[3], a[3], b[3], h = 1e-6;
            geo_pn_evaluate(&t, u, v, pos, nq);
            /* the geometric normal from central differences of the cubic patch */
            double pu0[3], pu1[3], pv0[3], pv1[3];
            geo_pn_evaluate(&t, u - h, v, pu0, NULL);
            geo_pn_evaluate(&t, u + h, v, pu1, NULL);
            geo_pn_evaluate(&t, u, v - h, pv0, NULL);
            geo_pn_evaluate(&t, u, v + h, pv1, NULL);
            for (int d = 0; d < 3; d++) {
                a[d] = pu1[d] - pu0[d];
                b[d] = pv1[d] - pv0[d];
            }
            double g[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
            double gl = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
            double w = 1 - u - v, lin[3] = {0, 0, w * n[2] + u * n[5] + v * n[8]};
            double ll = sqrt(lin[0] * lin[0] + lin[1] * lin[1] + lin[2] * lin[2]);
            err_quad = fmax(err_quad, acos(fmin(1, (g[0] * nq[0] + g[1] * nq[1] + g[2] * nq[2]) / gl)));
            err_lin = fmax(err_lin, acos(fmin(1, (g[0] * lin[0] + g[1] * lin[1] + g[2] * lin[2]) / (gl * ll))));
        }
    assert_true(err_quad < 0.75 * err_lin);
}

/* The FD grid against direct evaluation of the paper's formula. */
static void test_pn_grid_matches_direct(void **state)
{
    (void)state;
    const float p[9] = {0, 0, 0, 2, 0, 0.3f, 0.4f, 1.7f, -0.2f};
    const float n[9] = {0.1f, -0.2f, 1, -0.3f, 0.1f, 1, 0.2f, 0.4f, 1};
    geo_pn_triangle t;
    geo_pn_control_points(p, n, &t);
    const uint32_t levels[] = {1, 3, 8, 9, 10, 64, 100};
    for (int li = 0; li < 7; li++) {
        uint32_t L = levels[li];
        size_t count = (size_t)(L + 1) * (L + 2) / 2;
        float *pos = malloc(count * 12), *nrm = malloc(count * 12);
        geo_pn_grid(&t, L, pos, nrm);
        size_t g = 0;
        double worst = 0, worst_n = 0;
        for (uint32_t j = 0; j <= L; j++)
            for (uint32_t i = 0; i + j <= L; i++, g++) {
                double q[3], qn[3];
                geo_pn_evaluate(&t, (double)i / L, (double)j / L, q, qn);
                for (int d = 0; d < 3; d++) {
                    worst = fmax(worst, fabs(q[d] - pos[g * 3 + d]));
                    worst_n = fmax(worst_n, fabs(qn[d] - nrm[g * 3 + d]));
                }
            }
        assert_int_equal(g, count);
        assert_true(worst < 1e-6);
        assert_true(worst_n < 1e-6);
        free(pos);
        free(nrm);
    }
}

static void test_pn_bad_input(void **state)
{
    (void)state;
    geo_mesh *oct = octahedron(false), *out = NULL;
    geo_pn_options o = geo_pn_options_default();
    o.level = 0;
    assert_int_equal(geo_pn_tessellate(oct, &o, &out, NULL), GEO_ERR_INVALID_ARGUMENT);
    o.level = 100000;
    assert_int_equal(geo_pn_tessellate(oct, &o, &out, NULL), GEO_ERR_LIMIT);
    assert_non_null(strstr(geo_last_error(), "40,001,200,008 vertices"));
    o.level = 4;
    oct->positions[4] = NAN;
    assert_int_equal(geo_pn_tessellate(oct, &o, &out, NULL), GEO_ERR_INVALID_DATA);
    assert_null(out);
    geo_mesh_destroy(oct);
    geo_mesh *empty;
    assert_geo_ok(geo_mesh_create(NULL, &empty));
    assert_int_equal(geo_pn_tessellate(empty, &o, &out, NULL), GEO_ERR_INVALID_DATA);
    geo_mesh_destroy(empty);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_formats_agree),    cmocka_unit_test(test_uniform_matches_direct),
        cmocka_unit_test(test_example_watertight), cmocka_unit_test(test_teapot_watertight),
        cmocka_unit_test(test_adaptive),         cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_memory_limit),
        cmocka_unit_test(test_bpt_roundtrip),    cmocka_unit_test(test_allocator_everywhere),
        cmocka_unit_test(test_pn_flat),
        cmocka_unit_test(test_pn_octahedron),    cmocka_unit_test(test_pn_quadratic_normals),
        cmocka_unit_test(test_pn_grid_matches_direct), cmocka_unit_test(test_pn_bad_input),
        cmocka_unit_test(test_grid_long_runs),   cmocka_unit_test(test_grid_shared_edge_bits),
        cmocka_unit_test(test_grids_batch),      cmocka_unit_test(test_teapot_weld_matches_grids),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
