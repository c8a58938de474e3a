/* Hashing and an open-addressing hash set of element ids: the one kernel
 * behind every lookup of vertex identity by hashing (the mesh's weld and
 * normals, the STL reader's and the shapes' welds, the PN builder's border
 * welder, the OBJ reader's v/vt/vn triples, the material names of OBJ
 * usemtl and MTL newmtl). The table stores ids only; each
 * caller keeps its elements and says, through its equality test, which ones
 * are the same, so callers differ in what "equal" means (bitwise, by value)
 * but not in how the table probes, grows or orders anything. */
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

/* The hash of a NUL-terminated string (material names): FNV-1a over the
 * bytes, then the same final mix as hash_words, so the table's tag (high
 * half) and slot (low half) both depend on every byte. */
static inline uint64_t hash_string(const char *s)
{
    uint64_t h = 0xcbf29ce484222325ULL;
    for (const unsigned char *p = (const unsigned char *)s; *p; p++)
        h = (h ^ *p) * 0x100000001b3ULL;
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

/* The hash of three key words (a position's float bits with canonical
 * zeros, an OBJ v/vt/vn triple): three independent products rather than
 * hash_words' chain, as the readers and builders hash every corner they
 * weld. The high half (the table's tag) comes straight from the products,
 * the low half (the slot) has the high bits folded in. */
static inline uint64_t hash_words3(const uint32_t k[3])
{
    uint64_t h = ((uint64_t)k[0] * 0x9e3779b97f4a7c15ULL) ^ ((uint64_t)k[1] * 0xc2b2ae3d27d4eb4fULL) ^
                 ((uint64_t)k[2] * 0x165667b19e3779f9ULL);
    return h ^ (h >> 29);
}

/* The same by float_key, so +0 and -0 hash alike: right for bitwise equality
 * over canonical zeros and for equality by value. */
static inline uint64_t hash_position(const float *p)
{
    uint32_t k[3] = {float_key(p[0]), float_key(p[1]), float_key(p[2])};
    return hash_words3(k);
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

/* Stores `id` in the free slot `slot` of a table sized up front for every
 * id it will hold (init's `expected`), which therefore never grows. */
static inline void id_table_put_at(id_table *t, size_t slot, uint64_t hash, uint32_t id)
{
    t->slots[slot] = (hash & 0xffffffff00000000ULL) | id;
    t->used++;
}

static inline uint32_t slot_id(uint64_t e) { return (uint32_t)e; }
static inline bool slot_tag_matches(uint64_t e, uint64_t hash)
{
    return (e >> 32) == (hash >> 32);
}

/* The free slot for an element known not to be in the table. */
static inline size_t id_table_free_slot(const id_table *t, uint64_t hash)
{
    size_t i = (size_t)hash & t->mask;
    while (t->slots[i] != ID_EMPTY)
        i = (i + 1) & t->mask;
    return i;
}

/* The id of the first element, in probe order, with this hash that `equal`
 * accepts for `key` (*slot its slot), or UINT32_MAX with *slot the free
 * slot where it belongs.
 * Inline, so a static `equal` is inlined into the probe loop. */
static inline uint32_t id_table_find(const id_table *t, uint64_t hash,
                                     bool (*equal)(const void *context, uint32_t id, const void *key),
                                     const void *context, const void *key, size_t *slot)
{
    size_t i = (size_t)hash & t->mask;
    for (; t->slots[i] != ID_EMPTY; i = (i + 1) & t->mask) {
        uint64_t e = t->slots[i];
        if (slot_tag_matches(e, hash) && equal(context, slot_id(e), key)) {
            *slot = i;
            return slot_id(e);
        }
    }
    *slot = i;
    return UINT32_MAX;
}


#endif
