/* The worker pool of internal/thread_pool.h.
 *
 * pthreads rather than OpenMP: libgomp keeps one process-wide thread team
 * and global controls (omp_set_num_threads), which is the hidden state the
 * library promises not to have; it aborts the process when a thread fails
 * to start, where we must carry on with fewer; it cannot allocate through
 * the caller's geo_allocator, so the fault-injection test could not reach
 * it; and ThreadSanitizer reports false races inside an uninstrumented
 * libgomp. Our pieces are coarse (thousands of samples, whole rows), so a
 * mutex, two condition variables and an atomic counter are all it takes. */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/thread_pool.h"

struct geo_thread_pool {
    const geo_allocator *allocator;
    pthread_t *workers;
    uint32_t worker_capacity, worker_count; /* started workers; the caller is one more thread */
    pthread_mutex_t lock;
    pthread_cond_t wake, idle;
    /* The current job, guarded by lock except the piece counter. */
    uint64_t generation; /* bumped per run; a worker runs each generation once */
    bool quit;
    uint32_t busy; /* workers still inside the current job */
    geo_piece_fn fn;
    void *ctx;
    uint64_t pieces;
    atomic_uint_fast64_t next;   /* the next piece to claim */
    atomic_uint_fast64_t failed; /* lowest failing piece, or UINT64_MAX */
    geo_status status;           /* that piece's status and message */
    char message[1024];
};

uint32_t geo_thread_count(uint32_t requested)
{
    if (requested == 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        requested = n > 0 ? (uint32_t)(n < (long)GEO_THREADS_MAX ? n : (long)GEO_THREADS_MAX) : 1;
    }
    return requested < GEO_THREADS_MAX ? requested : GEO_THREADS_MAX;
}

/* Claims pieces until none are left or a lower piece has failed (a later
 * one cannot be the lowest failure, so running it would be wasted). */
static void run_pieces(geo_thread_pool *p)
{
    for (;;) {
        uint64_t i = atomic_fetch_add(&p->next, 1);
        if (i >= p->pieces || i > atomic_load(&p->failed))
            return;
        geo_status s = p->fn(p->ctx, i);
        if (s == GEO_OK)
            continue;
        pthread_mutex_lock(&p->lock);
        if (i < atomic_load(&p->failed)) {
            atomic_store(&p->failed, i);
            p->status = s;
            /* The message is thread-local: copy it for the caller's thread. */
            snprintf(p->message, sizeof p->message, "%s", geo_last_error());
        }
        pthread_mutex_unlock(&p->lock);
    }
}

static void *worker_main(void *arg)
{
    geo_thread_pool *p = arg;
    uint64_t seen = 0;
    pthread_mutex_lock(&p->lock);
    for (;;) {
        while (!p->quit && p->generation == seen)
            pthread_cond_wait(&p->wake, &p->lock);
        if (p->quit)
            break;
        seen = p->generation;
        pthread_mutex_unlock(&p->lock);
        run_pieces(p);
        pthread_mutex_lock(&p->lock);
        if (--p->busy == 0)
            pthread_cond_signal(&p->idle);
    }
    pthread_mutex_unlock(&p->lock);
    return NULL;
}

geo_status geo_thread_pool_create_limited(uint32_t threads, uint32_t max_started, const geo_allocator *al,
                                          geo_thread_pool **out)
{
    *out = NULL;
    uint32_t n = geo_thread_count(threads);
    geo_thread_pool *p = geo_alloc(al, sizeof *p);
    if (!p)
        return geo_fail_oom();
    memset(p, 0, sizeof *p);
    p->allocator = al;
    p->worker_capacity = n - 1;
    if (p->worker_capacity) {
        p->workers = geo_alloc_array(al, p->worker_capacity, sizeof *p->workers);
        if (!p->workers) {
            geo_free(al, p, sizeof *p);
            return geo_fail_oom();
        }
    }
    if (pthread_mutex_init(&p->lock, NULL) != 0) {
        geo_free_array(al, p->workers, p->worker_capacity, sizeof *p->workers);
        geo_free(al, p, sizeof *p);
        return geo_fail_oom();
    }
    if (pthread_cond_init(&p->wake, NULL) != 0) {
        pthread_mutex_destroy(&p->lock);
        geo_free_array(al, p->workers, p->worker_capacity, sizeof *p->workers);
        geo_free(al, p, sizeof *p);
        return geo_fail_oom();
    }
    if (pthread_cond_init(&p->idle, NULL) != 0) {
        pthread_cond_destroy(&p->wake);
        pthread_mutex_destroy(&p->lock);
        geo_free_array(al, p->workers, p->worker_capacity, sizeof *p->workers);
        geo_free(al, p, sizeof *p);
        return geo_fail_oom();
    }
    atomic_init(&p->next, 0);
    atomic_init(&p->failed, UINT64_MAX);
    /* A thread that does not start leaves fewer workers, not an error: the
     * pieces and their merge order do not depend on who runs them. */
    for (uint32_t i = 0; i < p->worker_capacity && i < max_started; i++) {
        if (pthread_create(&p->workers[p->worker_count], NULL, worker_main, p) != 0)
            break;
        p->worker_count++;
    }
    *out = p;
    return GEO_OK;
}

geo_status geo_thread_pool_create(uint32_t threads, const geo_allocator *al, geo_thread_pool **out)
{
    return geo_thread_pool_create_limited(threads, UINT32_MAX, al, out);
}

uint32_t geo_thread_pool_threads(const geo_thread_pool *p)
{
    return p->worker_count + 1;
}

geo_status geo_thread_pool_run(geo_thread_pool *p, uint64_t pieces, geo_piece_fn fn, void *ctx)
{
    if (pieces == 0)
        return GEO_OK;
    if (!p) {
        /* No pool: the caller's thread alone, in piece order, stopping at the
         * first failure (which is then the lowest). */
        for (uint64_t i = 0; i < pieces; i++) {
            geo_status s = fn(ctx, i);
            if (s)
                return s;
        }
        return GEO_OK;
    }
    pthread_mutex_lock(&p->lock);
    p->fn = fn;
    p->ctx = ctx;
    p->pieces = pieces;
    p->status = GEO_OK;
    p->message[0] = '\0';
    atomic_store(&p->next, 0);
    atomic_store(&p->failed, UINT64_MAX);
    /* One piece needs no helpers; waking them would only cost a round trip. */
    bool helpers = pieces > 1 && p->worker_count > 0;
    if (helpers) {
        p->busy = p->worker_count;
        p->generation++;
        pthread_cond_broadcast(&p->wake);
    }
    pthread_mutex_unlock(&p->lock);
    run_pieces(p);
    pthread_mutex_lock(&p->lock);
    while (helpers && p->busy > 0)
        pthread_cond_wait(&p->idle, &p->lock);
    geo_status s = p->status;
    pthread_mutex_unlock(&p->lock);
    if (s)
        return geo_fail(s, "%s", p->message);
    return GEO_OK;
}

void geo_thread_pool_destroy(geo_thread_pool *p)
{
    if (!p)
        return;
    pthread_mutex_lock(&p->lock);
    p->quit = true;
    pthread_cond_broadcast(&p->wake);
    pthread_mutex_unlock(&p->lock);
    for (uint32_t i = 0; i < p->worker_count; i++)
        pthread_join(p->workers[i], NULL);
    pthread_cond_destroy(&p->idle);
    pthread_cond_destroy(&p->wake);
    pthread_mutex_destroy(&p->lock);
    const geo_allocator *al = p->allocator;
    geo_free_array(al, p->workers, p->worker_capacity, sizeof *p->workers);
    geo_free(al, p, sizeof *p);
}

geo_status geo_parallel_for(uint32_t threads, const geo_allocator *al, uint64_t pieces, geo_piece_fn fn,
                            void *ctx)
{
    geo_thread_pool *p = NULL;
    geo_status s = GEO_OK;
    if (geo_thread_count(threads) > 1 && pieces > 1 && (s = geo_thread_pool_create(threads, al, &p)) != GEO_OK)
        return s;
    s = geo_thread_pool_run(p, pieces, fn, ctx);
    geo_thread_pool_destroy(p);
    return s;
}
