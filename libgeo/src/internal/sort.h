/* qsort for arrays that may be empty. The C standard makes qsort's base a
 * valid pointer even when n is 0 (C11 7.22.5), and an empty list's array is
 * often NULL; with fewer than two items there is nothing to sort anyway. */
#ifndef GEO_INTERNAL_SORT_H
#define GEO_INTERNAL_SORT_H

#include <stddef.h>
#include <stdlib.h>

static inline void geo_sort(void *base, size_t n, size_t size, int (*compare)(const void *, const void *))
{
    if (n < 2)
        return;
    qsort(base, n, size, compare);
}

#endif
