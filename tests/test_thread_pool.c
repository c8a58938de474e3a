/* The worker pool (internal/thread_pool.h) and the parallel calls built on
 * it: every piece runs exactly once for any thread count, a thread that
 * fails to start only means fewer threads, the lowest failing piece's error
 * reaches the caller with nothing leaked, and each parallel call gives the
 * same bytes with 1, 2, 3 and 8 threads (compare, the noise and diamond-square terrains). */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/compare.h"
#include "geo/shapes.h"
#include "geo/terrain.h"
#include "internal/thread_pool.h"

static const uint32_t thread_counts[] = {1, 2, 3, 8};
#define THREAD_COUNTS (sizeof thread_counts / sizeof thread_counts[0])

/* ---- the pool ------------------------------------------------------------ */

#define PIECES 1000u

typedef struct count_job {
    atomic_uint runs[PIECES];
} count_job;

static geo_status count_piece(void *ctx, uint64_t piece)
{
    count_job *j = ctx;
    atomic_fetch_add(&j->runs[piece], 1);
    return GEO_OK;
}

static void check_every_piece_once(geo_thread_pool *pool)
{
    count_job *j = calloc(1, sizeof *j);
    assert_non_null(j);
    /* Twice through the same pool: the second run must start afresh. */
    for (int round = 0; round < 2; round++) {
        assert_geo_ok(geo_thread_pool_run(pool, PIECES, count_piece, j));
        for (uint32_t i = 0; i < PIECES; i++)
            assert_int_equal(atomic_load(&j->runs[i]), (unsigned)round + 1);
    }
    free(j);
}

static void test_every_piece_once(void **state)
{
    (void)state;
    for (size_t t = 0; t < THREAD_COUNTS; t++) {
        geo_thread_pool *pool;
        assert_geo_ok(geo_thread_pool_create(thread_counts[t], NULL, &pool));
        assert_int_equal(geo_thread_pool_threads(pool), thread_counts[t]);
        check_every_piece_once(pool);
        assert_geo_ok(geo_thread_pool_run(pool, 0, count_piece, NULL)); /* no pieces, no call */
        geo_thread_pool_destroy(pool);
    }
    assert_true(geo_thread_count(0) >= 1);
    assert_int_equal(geo_thread_count(GEO_THREADS_MAX + 5), GEO_THREADS_MAX);
}

static void test_threads_that_fail_to_start(void **state)
{
    (void)state;
    /* 8 asked for, 0 or 2 workers started: the caller's thread does the rest. */
    for (uint32_t started = 0; started <= 2; started += 2) {
        geo_thread_pool *pool;
        assert_geo_ok(geo_thread_pool_create_limited(8, started, NULL, &pool));
        assert_int_equal(geo_thread_pool_threads(pool), started + 1);
        check_every_piece_once(pool);
        geo_thread_pool_destroy(pool);
    }
}

/* Pieces that allocate, some failing: a locked counting allocator, since the
 * workers allocate at the same time. */
typedef struct locked_alloc {
    geo_allocator hooks;
    pthread_mutex_t lock;
    long live;
} locked_alloc;

static void *la_allocate(void *user, size_t size)
{
    locked_alloc *a = user;
    pthread_mutex_lock(&a->lock);
    a->live++;
    pthread_mutex_unlock(&a->lock);
    return malloc(size);
}

static void la_deallocate(void *user, void *p, size_t size)
{
    (void)size;
    locked_alloc *a = user;
    pthread_mutex_lock(&a->lock);
    a->live--;
    pthread_mutex_unlock(&a->lock);
    free(p);
}

static void *la_reallocate(void *user, void *p, size_t old_size, size_t new_size)
{
    (void)user, (void)old_size;
    return realloc(p, new_size);
}

typedef struct alloc_job {
    locked_alloc *al;
    uint64_t fail_from; /* pieces at or after this index (and odd) fail */
} alloc_job;

static geo_status alloc_piece(void *ctx, uint64_t piece)
{
    alloc_job *j = ctx;
    void *p = j->al->hooks.allocate(j->al->hooks.user, 64);
    if (!p)
        return geo_fail_oom();
    geo_status s = GEO_OK;
    if (piece >= j->fail_from && piece % 2 == 1)
        s = geo_fail(GEO_ERR_OUT_OF_MEMORY, "piece %llu: out of memory", (unsigned long long)piece);
    j->al->hooks.deallocate(j->al->hooks.user, p, 64);
    return s;
}

static void test_failing_pieces(void **state)
{
    (void)state;
    locked_alloc la = {{la_allocate, la_reallocate, la_deallocate, NULL}, PTHREAD_MUTEX_INITIALIZER, 0};
    la.hooks.user = &la;
    for (size_t t = 0; t < THREAD_COUNTS; t++) {
        alloc_job j = {&la, 501};
        geo_status s = geo_parallel_for(thread_counts[t], &la.hooks, PIECES, alloc_piece, &j);
        assert_int_equal(s, GEO_ERR_OUT_OF_MEMORY);
        /* The lowest failing piece, whatever thread ran it or ran first. */
        assert_string_equal(geo_last_error(), "piece 501: out of memory");
        assert_int_equal(la.live, 0);
    }
    pthread_mutex_destroy(&la.lock);
}

/* ---- the parallel calls: the same bytes for 1, 2, 3 and 8 threads --------- */

static geo_mesh *shape(geo_shape_kind kind, uint32_t segments)
{
    geo_shape_options o = geo_shape_options_default();
    o.segments = segments;
    geo_mesh *m;
    assert_geo_ok(geo_shape_create(kind, &o, &m));
    return m;
}

static void test_compare_any_thread_count(void **state)
{
    (void)state;
    geo_mesh *a = shape(GEO_SHAPE_SPHERE, 48), *b = shape(GEO_SHAPE_ICOSPHERE, 0);
    geo_compare_stats first;
    /* Over one window of samples (65536), so the windows' order counts. */
    for (size_t t = 0; t < THREAD_COUNTS; t++) {
        geo_compare_options o = geo_compare_options_default();
        o.samples = 150000;
        o.seed = 7;
        o.threads = thread_counts[t];
        geo_compare_stats st;
        assert_geo_ok(geo_mesh_compare(a, b, &o, &st));
        if (t == 0) {
            first = st;
            assert_true(st.hausdorff > 0);
            assert_true(st.samples_a >= 149000);
            continue;
        }
        /* Field by field (the struct has padding); the doubles by their bits. */
        bool same = memcmp(&first.hausdorff, &st.hausdorff, sizeof(double) * 9) == 0 && first.flips == st.flips &&
                    first.manifold_a == st.manifold_a && first.manifold_b == st.manifold_b &&
                    first.samples_a == st.samples_a && first.samples_b == st.samples_b;
        if (!same)
            fail_msg("compare with %u threads: hausdorff %.17g / mean %.17g / rms %.17g / flips %u, "
                     "1 thread: %.17g / %.17g / %.17g / %u",
                     thread_counts[t], st.hausdorff, st.mean, st.rms, st.flips, first.hausdorff, first.mean,
                     first.rms, first.flips);
    }
    geo_mesh_destroy(a);
    geo_mesh_destroy(b);
}

static void test_terrain_any_thread_count(void **state)
{
    (void)state;
    static const geo_terrain_method methods[] = {GEO_TERRAIN_PERLIN, GEO_TERRAIN_SIMPLEX, GEO_TERRAIN_FBM,
                                                 GEO_TERRAIN_RIDGED, GEO_TERRAIN_TURBULENCE,
                                                 GEO_TERRAIN_DIAMOND_SQUARE};
    for (size_t m = 0; m < sizeof methods / sizeof *methods; m++) {
        for (int tile = 0; tile < 2; tile++) {
            if (tile && methods[m] == GEO_TERRAIN_SIMPLEX)
                continue; /* simplex has no periodic variant */
            geo_heightfield *first = NULL;
            for (size_t t = 0; t < THREAD_COUNTS; t++) {
                geo_terrain_options o = geo_terrain_options_default();
                o.method = methods[m];
                o.size = 301; /* not a whole number of row bands (diamond-square: 513) */
                o.seed = 11;
                o.tile = tile;
                o.threads = (uint16_t)thread_counts[t];
                geo_heightfield *f;
                assert_geo_ok(geo_terrain_generate(&o, &f, NULL));
                if (!first) {
                    first = f;
                    continue;
                }
                if (memcmp(first->data, f->data, (size_t)f->width * f->height * sizeof(float)) != 0)
                    fail_msg("terrain %s%s: %u threads differ from 1", geo_terrain_method_name(methods[m]),
                             tile ? " --tile" : "", thread_counts[t]);
                geo_heightfield_destroy(f);
            }
            geo_heightfield_destroy(first);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_piece_once),
        cmocka_unit_test(test_threads_that_fail_to_start),
        cmocka_unit_test(test_failing_pieces),
        cmocka_unit_test(test_compare_any_thread_count),
        cmocka_unit_test(test_terrain_any_thread_count),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
