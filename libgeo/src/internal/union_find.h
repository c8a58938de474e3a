/* Union-find over uint32_t ids in a caller's parent array (parent[i] = i to
 * start). Path halving keeps finds near constant time. geo_uf_union keeps
 * the smallest element of a set as its root, which lets callers number sets
 * in one ascending pass. Inline: the loops that use it call it per element. */
#ifndef GEO_INTERNAL_UNION_FIND_H
#define GEO_INTERNAL_UNION_FIND_H

#include <stdint.h>

static inline uint32_t geo_uf_find(uint32_t *parent, uint32_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

static inline void geo_uf_union(uint32_t *parent, uint32_t a, uint32_t b)
{
    a = geo_uf_find(parent, a);
    b = geo_uf_find(parent, b);
    if (a < b)
        parent[b] = a;
    else if (b < a)
        parent[a] = b;
}

#endif
