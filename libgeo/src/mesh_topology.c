/* The corner ring and edge buckets of internal/mesh_topology.h. */
#include <stdlib.h>
#include <string.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/mesh_topology.h"

geo_status geo_corner_ring_build(const geo_mesh *m, corner_ring *r)
{
    uint32_t ni = m->face_offsets[m->face_count];
    r->corners = ni;
    r->next = NULL;
    if (ni == (uint64_t)m->face_count * 3)
        return GEO_OK;
    r->next = geo_alloc_array(m->allocator, ni, 4);
    if (!r->next)
        return geo_fail_oom();
    for (uint32_t f = 0; f < m->face_count; f++) {
        uint32_t b = m->face_offsets[f], e = m->face_offsets[f + 1];
        for (uint32_t c = b; c + 1 < e; c++)
            r->next[c] = c + 1;
        r->next[e - 1] = b;
    }
    return GEO_OK;
}

void geo_corner_ring_free(const geo_mesh *m, corner_ring *r)
{
    if (r->next)
        geo_free_array(m->allocator, r->next, r->corners, 4);
    r->next = NULL;
}


static int compare_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

void geo_sort_u64(uint64_t *v, uint32_t n)
{
    if (n > 24) {
        qsort(v, n, sizeof *v, compare_u64);
        return;
    }
    for (uint32_t i = 1; i < n; i++) {
        uint64_t x = v[i];
        uint32_t j = i;
        while (j > 0 && v[j - 1] > x) {
            v[j] = v[j - 1];
            j--;
        }
        v[j] = x;
    }
}

geo_status geo_edge_buckets_build(const geo_mesh *m, const corner_ring *ring, const uint32_t *key,
                                     uint32_t keys, edge_buckets *eb)
{
    const geo_allocator *a = m->allocator;
    const uint32_t *idx = m->indices;
    uint32_t ni = m->face_offsets[m->face_count];
    memset(eb, 0, sizeof *eb);
    eb->keys = keys;
    eb->offsets = geo_alloc_array(a, (uint64_t)keys + 1, 4);
    if (!eb->offsets)
        return geo_fail_oom();
    memset(eb->offsets, 0, ((size_t)keys + 1) * 4);
    for (uint32_t c = 0; c < ni; c++) {
        uint32_t u = idx[c], w = idx[ring_next(ring, c)];
        if (key) {
            u = key[u];
            w = key[w];
        }
        if (u != w)
            eb->offsets[(u < w ? u : w) + 1]++;
    }
    for (uint32_t k = 0; k < keys; k++)
        eb->offsets[k + 1] += eb->offsets[k];
    eb->count = eb->offsets[keys];
    eb->entries = geo_alloc_array(a, eb->count, 8);
    if (!eb->entries) {
        geo_free_array(a, eb->offsets, (uint64_t)keys + 1, 4);
        eb->offsets = NULL; /* the caller's edge_buckets_free must not free it again */
        return geo_fail_oom();
    }
    /* Scatter with offsets[k] as a cursor; afterwards offsets[k] is the end
     * of bucket k, so shifting by one restores the starts. */
    for (uint32_t c = 0; c < ni; c++) {
        uint32_t u = idx[c], w = idx[ring_next(ring, c)];
        if (key) {
            u = key[u];
            w = key[w];
        }
        if (u == w)
            continue;
        uint32_t lo = u < w ? u : w, hi = u < w ? w : u;
        eb->entries[eb->offsets[lo]++] = ((uint64_t)hi << 32) | c;
    }
    memmove(eb->offsets + 1, eb->offsets, (size_t)keys * 4);
    eb->offsets[0] = 0;
    for (uint32_t k = 0; k < keys; k++)
        geo_sort_u64(eb->entries + eb->offsets[k], eb->offsets[k + 1] - eb->offsets[k]);
    return GEO_OK;
}

void geo_edge_buckets_free(const geo_mesh *m, edge_buckets *eb)
{
    geo_free_array(m->allocator, eb->offsets, (uint64_t)eb->keys + 1, 4);
    geo_free_array(m->allocator, eb->entries, eb->count, 8);
    memset(eb, 0, sizeof *eb);
}
