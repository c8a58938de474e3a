/* The fBm grid of geo/noise.h with its rows spread over a worker pool, for
 * the callers inside the library that take a thread count in their options
 * (geo_terrain_generate). The bits are those of geo_fbm2_grid for any
 * `threads` (0: every core); see internal/thread_pool.h. */
#ifndef GEO_INTERNAL_NOISE_GRID_H
#define GEO_INTERNAL_NOISE_GRID_H

#include <stddef.h>
#include <stdint.h>

#include "geo/noise.h"

geo_status geo_fbm2_grid_threads(const geo_allocator *allocator, float x0, float dx, float y0, float dy,
                                 uint32_t width, uint32_t height, const geo_fbm_options *options, uint32_t seed,
                                 float *out, size_t stride, uint32_t threads);

#endif
