/* Byte estimates for the memory-limit checks (geo_check_memory in
 * geo/core.h): saturating arithmetic, so an estimate too large for 64 bits
 * is simply more than any limit instead of wrapping round to a small one. */
#ifndef GEO_INTERNAL_MEMORY_LIMIT_H
#define GEO_INTERNAL_MEMORY_LIMIT_H

#include <stdint.h>

#include "geo/core.h"

static inline uint64_t geo_sat_add(uint64_t a, uint64_t b)
{
    return a > UINT64_MAX - b ? UINT64_MAX : a + b;
}

static inline uint64_t geo_sat_mul(uint64_t a, uint64_t b)
{
    return a != 0 && b > UINT64_MAX / a ? UINT64_MAX : a * b;
}

/* a * b + c * d + ..., the usual shape of an estimate: counts times bytes each. */
static inline uint64_t geo_sat_mul_add(uint64_t sum, uint64_t count, uint64_t bytes_each)
{
    return geo_sat_add(sum, geo_sat_mul(count, bytes_each));
}

static inline uint64_t geo_memory_limit_or_default(uint64_t limit)
{
    return limit ? limit : GEO_MEMORY_LIMIT_DEFAULT;
}

#endif
