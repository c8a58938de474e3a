/* Allocation through the optional geo_allocator hooks, with overflow-checked
 * sizes. A NULL allocator means the C library. */
#ifndef GEO_INTERNAL_ALLOC_H
#define GEO_INTERNAL_ALLOC_H

#include <stdint.h>
#include <stdlib.h>

#include "geo/core.h"

static inline void *geo_alloc(const geo_allocator *a, size_t size)
{
    if (size == 0)
        size = 1;
    return a ? a->allocate(a->user, size) : malloc(size);
}

static inline void *geo_realloc(const geo_allocator *a, void *ptr, size_t old_size, size_t new_size)
{
    if (new_size == 0)
        new_size = 1;
    return a ? a->reallocate(a->user, ptr, old_size, new_size) : realloc(ptr, new_size);
}

static inline void geo_free(const geo_allocator *a, void *ptr, size_t size)
{
    if (!ptr)
        return;
    if (a)
        a->deallocate(a->user, ptr, size);
    else
        free(ptr);
}

/* count * size, or SIZE_MAX when that overflows (so the allocation fails). */
static inline size_t geo_array_bytes(uint64_t count, size_t size)
{
    if (size != 0 && count > SIZE_MAX / size)
        return SIZE_MAX;
    return (size_t)count * size;
}

#endif
