/* The id table of internal/hash_table.h: creation, growth, release. */
#include <string.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/hash_table.h"

geo_status geo_id_table_init(id_table *t, const geo_allocator *a, size_t expected,
                                uint64_t (*rehash)(const void *, uint32_t), const void *context)
{
    size_t cap = 256;
    while (cap / 2 < expected && cap < ((size_t)1 << 40))
        cap *= 2;
    t->slots = geo_alloc_array(a, cap, sizeof(uint64_t));
    if (!t->slots)
        return geo_fail_oom();
    memset(t->slots, 0xff, cap * sizeof(uint64_t));
    t->mask = cap - 1;
    t->used = 0;
    t->allocator = a;
    t->rehash = rehash;
    t->context = context;
    return GEO_OK;
}

void geo_id_table_free(id_table *t)
{
    geo_free_array(t->allocator, t->slots, t->mask + 1, sizeof(uint64_t));
    t->slots = NULL;
}

geo_status geo_id_table_grow(id_table *t)
{
    size_t cap = (t->mask + 1) * 2;
    uint64_t *slots = geo_alloc_array(t->allocator, cap, sizeof(uint64_t));
    if (!slots)
        return geo_fail_oom();
    memset(slots, 0xff, cap * sizeof(uint64_t));
    for (size_t i = 0; i <= t->mask; i++) {
        uint64_t e = t->slots[i];
        if (e == ID_EMPTY)
            continue;
        uint64_t h = t->rehash(t->context, (uint32_t)e);
        size_t j = (size_t)h & (cap - 1);
        while (slots[j] != ID_EMPTY)
            j = (j + 1) & (cap - 1);
        slots[j] = e;
    }
    geo_free_array(t->allocator, t->slots, t->mask + 1, sizeof(uint64_t));
    t->slots = slots;
    t->mask = cap - 1;
    return GEO_OK;
}
