/* Growable arrays: the one push-and-grow step (capacity doubling, sizes
 * checked for overflow) behind the lists the modules build their results
 * in, through the optional geo_allocator hooks of internal/alloc.h. */
#ifndef GEO_INTERNAL_GROWABLE_H
#define GEO_INTERNAL_GROWABLE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "internal/alloc.h"

/* Makes room for at least `need` items of item_size bytes in *items, which
 * holds *capacity of them. An empty array starts at `first` items; a full
 * one doubles, so n pushes cost O(n) copying. The allocator is told the
 * old size the array was allocated with. On failure (out of memory, or a
 * size past SIZE_MAX) it returns false and leaves *items and *capacity as
 * they were: the array is still the caller's to free with *capacity. */
static inline bool geo_grow(const geo_allocator *a, void **items, size_t *capacity, size_t need, size_t item_size,
                            size_t first)
{
    if (need <= *capacity)
        return true;
    size_t cap = *capacity ? *capacity : first;
    if (cap == 0)
        cap = 1;
    while (cap < need) {
        if (cap > SIZE_MAX / 2)
            return false;
        cap *= 2;
    }
    size_t bytes = geo_array_bytes(cap, item_size);
    if (bytes == SIZE_MAX)
        return false;
    void *p = geo_realloc(a, *items, *capacity * item_size, bytes);
    if (!p)
        return false;
    *items = p;
    *capacity = cap;
    return true;
}

#endif
