/* Allocation through the optional geo_allocator hooks, with overflow-checked
 * sizes. A NULL allocator means the C library. */
#ifndef GEO_INTERNAL_ALLOC_H
#define GEO_INTERNAL_ALLOC_H

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "geo/core.h"

static inline void *geo_alloc(const geo_allocator *a, size_t size)
{
    if (size == 0)
        size = 1;
    return a ? a->allocate(a->user, size) : malloc(size);
}

/* A zero-filled block; for the C library calloc, whose fresh pages come
 * zeroed without being touched. */
static inline void *geo_alloc_zeroed(const geo_allocator *a, size_t size)
{
    if (size == 0)
        size = 1;
    if (!a)
        return calloc(1, size);
    void *p = a->allocate(a->user, size);
    if (p)
        memset(p, 0, size);
    return p;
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

/* Arrays of count elements, freed with the same count: for scratch that
 * goes through an object's allocator (so an embedding application sees
 * every byte) with the size checked for overflow. */
static inline void *geo_alloc_array(const geo_allocator *a, uint64_t count, size_t elem)
{
    size_t bytes = geo_array_bytes(count, elem);
    if (bytes == SIZE_MAX)
        return NULL;
    return geo_alloc(a, bytes);
}

static inline void geo_free_array(const geo_allocator *a, void *p, uint64_t count, size_t elem)
{
    size_t bytes = geo_array_bytes(count, elem);
    geo_free(a, p, bytes ? bytes : 1); /* geo_alloc rounds 0 up to 1 */
}

/* NUL-terminated strings owned through an allocator; the size handed back
 * to it is strlen + 1, as allocated. NULL passes through both. */
static inline char *geo_strdup(const geo_allocator *a, const char *s)
{
    if (!s)
        return NULL;
    size_t n = strlen(s) + 1;
    char *p = (char *)geo_alloc(a, n);
    if (p)
        memcpy(p, s, n);
    return p;
}

static inline void geo_strfree(const geo_allocator *a, char *s)
{
    if (s)
        geo_free(a, s, strlen(s) + 1);
}

#endif
