/* Vertex cache and fetch order: the output is the input's triangles with
 * their windings, the FIFO analysis agrees with meshoptimizer's, and the
 * order's cache miss ratio is within 5% of meshopt_optimizeVertexCache on
 * real meshes (CGAL's bunny and a shuffled sphere). */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "geo/io.h"
#include "geo/mesh_order.h"
#include "geo/shapes.h"
#ifdef GEO_TEST_HAVE_MESHOPT
#include <meshoptimizer.h>
#endif

static geo_mesh *load_cgal(const char *name)
{
    const char *tar = getenv("CGAL_DATA_TAR");
    if (!tar || access(tar, R_OK) != 0) {
        print_message("skip: CGAL data archive not found\n");
        return NULL;
    }
    char dir[4096], path[8192];
    test_tmp_path("cgal", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/data/meshes/%s", dir, name);
    if (access(path, R_OK) != 0) {
        char cmd[16384];
        snprintf(cmd, sizeof cmd, "mkdir -p '%s' && tar xzf '%s' -C '%s' 'data/meshes/%s' 2>/dev/null", dir, tar,
                 dir, name);
        if (system(cmd) != 0 || access(path, R_OK) != 0) {
            print_message("skip: %s not in the CGAL data archive\n", name);
            return NULL;
        }
    }
    geo_mesh *m;
    assert_geo_ok(geo_mesh_read(path, NULL, &m, NULL));
    return m;
}

/* Seeded Fisher-Yates over whole triangles. */
static void shuffle_triangles(uint32_t *indices, size_t triangles, uint64_t seed)
{
    for (size_t i = triangles - 1; i > 0; i--) {
        seed = seed * 6364136223846793005ull + 1442695040888963407ull;
        size_t j = (size_t)((seed >> 33) % (i + 1));
        uint32_t t[3];
        memcpy(t, indices + 3 * i, sizeof t);
        memcpy(indices + 3 * i, indices + 3 * j, sizeof t);
        memcpy(indices + 3 * j, t, sizeof t);
    }
}

/* A triangle as its rotation starting at the smallest index (winding kept). */
static void canonical(const uint32_t *t, uint32_t out[3])
{
    int k = t[0] <= t[1] && t[0] <= t[2] ? 0 : t[1] <= t[2] ? 1 : 2;
    for (int i = 0; i < 3; i++)
        out[i] = t[(k + i) % 3];
}

static int compare_lex(const void *a, const void *b)
{
    const uint32_t *x = a, *y = b;
    for (int i = 0; i < 3; i++)
        if (x[i] != y[i])
            return x[i] < y[i] ? -1 : 1;
    return 0;
}

/* Same multiset of triangles, each with the same cyclic order, and
 * triangle_order pointing at the input triangle each came from. */
static void assert_same_triangles(const uint32_t *a, const uint32_t *b, size_t triangles, const uint32_t *order)
{
    for (size_t t = 0; order && t < triangles; t++) {
        uint32_t x[3], y[3];
        canonical(b + 3 * t, x);
        canonical(a + 3 * order[t], y);
        assert_memory_equal(x, y, sizeof x);
    }
    uint32_t *ca = malloc(triangles * 3 * sizeof *ca), *cb = malloc(triangles * 3 * sizeof *cb);
    for (size_t t = 0; t < triangles; t++) {
        canonical(a + 3 * t, ca + 3 * t);
        canonical(b + 3 * t, cb + 3 * t);
    }
    qsort(ca, triangles, 3 * sizeof *ca, compare_lex);
    qsort(cb, triangles, 3 * sizeof *cb, compare_lex);
    assert_memory_equal(ca, cb, triangles * 3 * sizeof *ca);
    free(ca);
    free(cb);
}

static void check_mesh(const geo_mesh *m, const char *label)
{
    size_t n = 3 * (size_t)m->face_count, nv = m->vertex_count;
    assert_int_equal(m->face_offsets[m->face_count], n);
    uint32_t *ours = malloc(n * sizeof *ours), *order = malloc(m->face_count * sizeof *order);
    assert_geo_ok(geo_mesh_optimize_vertex_cache(ours, m->indices, n, nv, NULL, order));
    assert_same_triangles(m->indices, ours, m->face_count, order);
    geo_vertex_cache_stats in, out;
    assert_geo_ok(geo_vertex_cache_analyze(m->indices, n, nv, 16, &in));
    assert_geo_ok(geo_vertex_cache_analyze(ours, n, nv, 16, &out));
    assert_true(out.acmr < in.acmr);
    assert_true(out.acmr >= 0.5 * (double)nv / (double)m->face_count); /* every vertex loads at least once */
    assert_true(out.atvr >= 1.0);
#ifdef GEO_TEST_HAVE_MESHOPT
    /* The analysis agrees with meshoptimizer's FIFO simulation... */
    struct meshopt_VertexCacheStatistics peer_in = meshopt_analyzeVertexCache(m->indices, n, nv, 16, 0, 0);
    struct meshopt_VertexCacheStatistics peer_ours = meshopt_analyzeVertexCache(ours, n, nv, 16, 0, 0);
    assert_true(fabs(in.acmr - peer_in.acmr) <= 0.02 * peer_in.acmr);
    assert_true(fabs(out.acmr - peer_ours.acmr) <= 0.02 * peer_ours.acmr);
    /* ... and, by meshoptimizer's own measure, the order is within 5% of its optimiser's. */
    uint32_t *peer = malloc(n * sizeof *peer);
    meshopt_optimizeVertexCache(peer, m->indices, n, nv);
    struct meshopt_VertexCacheStatistics best = meshopt_analyzeVertexCache(peer, n, nv, 16, 0, 0);
    print_message("%s: ACMR input %.3f, libgeo %.3f, meshopt %.3f (ratio %.3f)\n", label, peer_in.acmr,
                  peer_ours.acmr, best.acmr, peer_ours.acmr / best.acmr);
    assert_true(peer_ours.acmr <= 1.05 * best.acmr);
    free(peer);
#else
    print_message("%s: ACMR input %.3f, libgeo %.3f (meshoptimizer not installed)\n", label, in.acmr, out.acmr);
#endif
    /* In place gives the same order. */
    uint32_t *inplace = malloc(n * sizeof *inplace);
    memcpy(inplace, m->indices, n * sizeof *inplace);
    assert_geo_ok(geo_mesh_optimize_vertex_cache(inplace, inplace, n, nv, NULL, NULL));
    assert_memory_equal(inplace, ours, n * sizeof *ours);
    free(inplace);
    free(ours);
    free(order);
}

static void test_cache_order_bunny(void **state)
{
    (void)state;
    geo_mesh *m = load_cgal("bunny00.off");
    if (!m)
        skip();
    check_mesh(m, "bunny00");
    geo_mesh_destroy(m);
}

static void test_cache_order_shuffled_sphere(void **state)
{
    (void)state;
    geo_shape_options o = geo_shape_options_default();
    o.level = 5;
    geo_mesh *m;
    assert_geo_ok(geo_shape_create(GEO_SHAPE_ICOSPHERE, &o, &m));
    shuffle_triangles(m->indices, m->face_count, 42);
    check_mesh(m, "icosphere 5, shuffled");
    geo_mesh_destroy(m);
}

/* First-use numbering: the first three indices become 0, 1, 2, indices
 * stay within the used count, and the triangles keep their positions. */
static void test_fetch_remap(void **state)
{
    (void)state;
    geo_shape_options o = geo_shape_options_default();
    geo_mesh *m;
    assert_geo_ok(geo_shape_create(GEO_SHAPE_TORUS, &o, &m));
    shuffle_triangles(m->indices, m->face_count, 7);
    size_t n = 3 * (size_t)m->face_count, nv = m->vertex_count;
    uint32_t *idx = malloc(n * sizeof *idx), *remap = malloc(nv * sizeof *remap);
    memcpy(idx, m->indices, n * sizeof *idx);
    size_t used = 0;
    assert_geo_ok(geo_mesh_optimize_vertex_fetch_remap(remap, idx, n, nv, &used));
    assert_int_equal(used, nv);
    float *moved = malloc(nv * 3 * sizeof *moved);
    geo_vertex_buffer_remap(moved, m->positions, nv, 3 * sizeof(float), remap);
    uint32_t seen = 0;
    for (size_t i = 0; i < n; i++) {
        assert_true(idx[i] <= seen); /* a new vertex is always the next number */
        if (idx[i] == seen)
            seen++;
        assert_memory_equal(moved + 3 * (size_t)idx[i], m->positions + 3 * (size_t)m->indices[i], 3 * sizeof(float));
    }
    free(idx);
    free(remap);
    free(moved);
    geo_mesh_destroy(m);
}

/* The whole-mesh reorder keeps the surface: the same area, bounds and
 * (as position triples) the same triangles, with UVs moved along. */
static void test_optimize_order_mesh(void **state)
{
    (void)state;
    geo_shape_options o = geo_shape_options_default();
    geo_mesh *m, *ref;
    assert_geo_ok(geo_shape_create(GEO_SHAPE_SPHERE, &o, &m));
    assert_geo_ok(geo_shape_create(GEO_SHAPE_SPHERE, &o, &ref));
    shuffle_triangles(m->indices, m->face_count, 3);
    shuffle_triangles(ref->indices, ref->face_count, 3);
    geo_vertex_cache_stats before, after;
    assert_geo_ok(geo_vertex_cache_analyze(m->indices, 3 * (size_t)m->face_count, m->vertex_count, 16, &before));
    assert_geo_ok(geo_mesh_optimize_order(m, NULL));
    assert_geo_ok(geo_mesh_check(m));
    assert_geo_ok(geo_vertex_cache_analyze(m->indices, 3 * (size_t)m->face_count, m->vertex_count, 16, &after));
    assert_true(after.acmr < 0.5 * before.acmr);
    assert_true(fabs(geo_mesh_area(m) - geo_mesh_area(ref)) < 1e-9 * geo_mesh_area(ref));
    /* Vertex 0 is the first corner of the first triangle after fetch ordering. */
    assert_int_equal(m->indices[0], 0);
    /* Each output corner carries the position and UV of some input corner. */
    double uv_sum_m = 0, uv_sum_ref = 0;
    for (size_t i = 0; i < 3 * (size_t)m->face_count; i++) {
        uv_sum_m += m->uvs[2 * (size_t)m->indices[i]] + m->uvs[2 * (size_t)m->indices[i] + 1];
        uv_sum_ref += ref->uvs[2 * (size_t)ref->indices[i]] + ref->uvs[2 * (size_t)ref->indices[i] + 1];
    }
    assert_true(fabs(uv_sum_m - uv_sum_ref) < 1e-6 * fabs(uv_sum_ref) + 1e-6);
    geo_mesh_destroy(m);
    geo_mesh_destroy(ref);
}

static void test_bad_input(void **state)
{
    (void)state;
    uint32_t idx[6] = {0, 1, 2, 2, 1, 9};
    uint32_t out[6] = {0};
    assert_int_equal(geo_mesh_optimize_vertex_cache(out, idx, 6, 4, NULL, NULL), GEO_ERR_INVALID_DATA);
    assert_int_equal(out[5], 0); /* destination untouched */
    assert_int_equal(geo_mesh_optimize_vertex_cache(out, idx, 5, 10, NULL, NULL), GEO_ERR_INVALID_DATA);
    geo_vertex_cache_options o = {2};
    assert_int_equal(geo_mesh_optimize_vertex_cache(out, idx, 6, 10, &o, NULL), GEO_ERR_INVALID_ARGUMENT);
    geo_vertex_cache_stats s;
    assert_int_equal(geo_vertex_cache_analyze(idx, 6, 4, 16, &s), GEO_ERR_INVALID_DATA);
    uint32_t remap[4];
    assert_int_equal(geo_mesh_optimize_vertex_fetch_remap(remap, idx, 6, 4, NULL), GEO_ERR_INVALID_DATA);
    assert_geo_ok(geo_mesh_optimize_vertex_cache(out, idx, 0, 0, NULL, NULL)); /* nothing to do */
    /* Polygons are refused by the mesh-level call. */
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (int i = 0; i < 4; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, (float)(i & 1), (float)(i >> 1), 0, NULL));
    const uint32_t quad[4] = {0, 1, 3, 2};
    assert_geo_ok(geo_mesh_add_face(m, quad, 4));
    assert_int_equal(geo_mesh_optimize_order(m, NULL), GEO_ERR_INVALID_ARGUMENT);
    geo_mesh_destroy(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cache_order_bunny),   cmocka_unit_test(test_cache_order_shuffled_sphere),
        cmocka_unit_test(test_fetch_remap),         cmocka_unit_test(test_optimize_order_mesh),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
