/* A small worker pool for the parallel paths (compare, terrain, normals,
 * OBJ reading). One pool per call, or one the caller creates and hands to
 * several steps of a call: the library keeps no pool of its own.
 *
 * Determinism is the caller's half of the contract: split the work into
 * pieces fixed by the input (never by the thread count), let each piece
 * write only its own output, and merge in piece order. The pool only
 * decides which thread runs which piece, so the bytes cannot depend on it.
 *
 * Entry points:
 *   geo_thread_count(requested)           0 -> the cores online, capped
 *   geo_thread_pool_create(threads, al, &pool)
 *   geo_thread_pool_run(pool, pieces, fn, ctx)
 *   geo_thread_pool_threads(pool)         threads that actually run pieces
 *   geo_thread_pool_destroy(pool)
 *   geo_parallel_for(threads, al, pieces, fn, ctx)   create + run + destroy
 *
 * A worker thread that fails to start is not an error: the pool runs with
 * the threads it has (at least the caller's), and the result is the same.
 * A piece that fails (GEO_ERR_OUT_OF_MEMORY from an allocation in a worker)
 * makes run() return the status and message of the lowest failing piece,
 * after every worker has finished its piece: nothing is left running and
 * each piece frees what it allocated. */
#ifndef GEO_INTERNAL_THREAD_POOL_H
#define GEO_INTERNAL_THREAD_POOL_H

#include <stdint.h>

#include "geo/core.h"

/* More threads than this is a typo, not a machine. */
#define GEO_THREADS_MAX 1024u

typedef struct geo_thread_pool geo_thread_pool;

/* One piece of work; piece < the count given to run(). */
typedef geo_status (*geo_piece_fn)(void *ctx, uint64_t piece);

uint32_t geo_thread_count(uint32_t requested);

/* threads: 0 = every core. The pool's memory goes through al (may be NULL). */
geo_status geo_thread_pool_create(uint32_t threads, const geo_allocator *al, geo_thread_pool **out);

/* As geo_thread_pool_create, but at most max_started worker threads start,
 * as if pthread_create failed for the others: for the tests of that path. */
geo_status geo_thread_pool_create_limited(uint32_t threads, uint32_t max_started, const geo_allocator *al,
                                          geo_thread_pool **out);

uint32_t geo_thread_pool_threads(const geo_thread_pool *pool);

/* Runs fn(ctx, i) for every i in [0, pieces) and returns when all are done.
 * The calling thread runs pieces too. Not reentrant: one run at a time. A
 * NULL pool runs them all on the calling thread (a one-thread call need not
 * allocate a pool). */
geo_status geo_thread_pool_run(geo_thread_pool *pool, uint64_t pieces, geo_piece_fn fn, void *ctx);

void geo_thread_pool_destroy(geo_thread_pool *pool);

geo_status geo_parallel_for(uint32_t threads, const geo_allocator *al, uint64_t pieces, geo_piece_fn fn,
                            void *ctx);

#endif
