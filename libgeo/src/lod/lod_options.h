/* The rules every simplifier behind geo/lod.h shares (geo_lod_simplify and
 * the peers of geo/lod_peer.h): what options are valid, what no criterion
 * means, and which triangle count the criteria aim at. */
#ifndef GEO_LOD_OPTIONS_H
#define GEO_LOD_OPTIONS_H

#include <math.h>
#include <stdbool.h>
#include <stdint.h>

#include "geo/lod.h"

/* With no criterion the ratio is this. */
#define GEO_LOD_DEFAULT_RATIO 0.5

/* The triangle count criteria aim at: with several the first reached stops,
 * so the larger count wins (0: neither a count nor a ratio). */
static inline uint64_t geo_lod_target_count(uint64_t target_triangles, double ratio, uint64_t triangles)
{
    uint64_t t = target_triangles;
    if (ratio > 0) {
        uint64_t r = (uint64_t)llround(ratio * (double)triangles);
        t = t > r ? t : r;
    }
    return t;
}

/* Validates `options` (NULL: the defaults) into *out: the ratio in [0, 1],
 * the error finite and non-negative. With default_ratio, no criterion at all
 * becomes a ratio of GEO_LOD_DEFAULT_RATIO. *target (may be NULL) receives
 * geo_lod_target_count for an input of `triangles`. */
geo_status geo_lod_options_resolve(const geo_lod_options *options, uint64_t triangles, bool default_ratio,
                                   geo_lod_options *out, uint64_t *target);

#endif
