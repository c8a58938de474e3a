/* Hashing and an open-addressing hash set of element ids, for the mesh
 * processing that finds vertex identity by hashing (weld, normals). */
#ifndef GEO_INTERNAL_HASH_TABLE_H
#define GEO_INTERNAL_HASH_TABLE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "geo/core.h"

static inline uint64_t hash_mix(uint64_t h)
{
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdULL;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ULL;
    h ^= h >> 33;
    return h;
}

static inline uint64_t hash_words(const uint32_t *w, unsigned n)
{
    uint64_t h = 0x243f6a8885a308d3ULL;
    for (unsigned i = 0; i < n; i++)
        h = (h ^ w[i]) * 0x9e3779b97f4a7c15ULL;
    return hash_mix(h);
}

/* Hash-table lookups over millions of vertices are bound by cache misses,
 * not arithmetic: the weld and normal loops hash a few vertices ahead and ask for
 * their slots early. A hint only; other compilers get a no-op. */
#if defined(__GNUC__)
#define GEO_PREFETCH(address) __builtin_prefetch(address)
#else
#define GEO_PREFETCH(address) ((void)(address))
#endif
enum { LOOKAHEAD = 16 };

/* Bits of a float for hashing and comparison, with -0 folded into +0 so
 * that generators producing sin(pi) = -0 still weld with +0. */
static inline uint32_t float_key(float f)
{
    uint32_t u;
    if (f == 0.0f)
        f = 0.0f;
    memcpy(&u, &f, sizeof u);
    return u;
}

/* Open-addressing hash set of element ids. Each slot holds (tag << 32 | id)
 * so most mismatches are rejected without touching the element; the table
 * doubles at half load, recomputing hashes through `rehash`. */
#define ID_EMPTY UINT64_MAX
typedef struct id_table {
    uint64_t *slots;
    size_t mask, used;
    const geo_allocator *allocator;
    uint64_t (*rehash)(const void *context, uint32_t id);
    const void *context;
} id_table;


geo_status geo_id_table_init(id_table *t, const geo_allocator *a, size_t expected,
                             uint64_t (*rehash)(const void *, uint32_t), const void *context);
void geo_id_table_free(id_table *t);
/* Doubles the table, re-placing every id by its rehash. */
geo_status geo_id_table_grow(id_table *t);

/* Stores `id` in the free slot `slot` found by a failed probe. */
static inline geo_status id_table_insert_at(id_table *t, size_t slot, uint64_t hash, uint32_t id)
{
    t->slots[slot] = (hash & 0xffffffff00000000ULL) | id;
    t->used++;
    if (t->used * 2 > t->mask + 1)
        return geo_id_table_grow(t);
    return GEO_OK;
}

static inline uint32_t slot_id(uint64_t e) { return (uint32_t)e; }
static inline bool slot_tag_matches(uint64_t e, uint64_t hash)
{
    return (e >> 32) == (hash >> 32);
}


#endif
