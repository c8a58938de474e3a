/* Building an output mesh from generated points: the welding builder and
 * the in-place writer declared in internal/mesh_build.h. */
#define _DEFAULT_SOURCE /* madvise */
#include <math.h>
#include <stdint.h>
#include <string.h>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/mesh_build.h"

/* ---- mesh_builder ---------------------------------------------------------------- */

static uint64_t welder_rehash(const void *positions, uint32_t v)
{
    return welder_hash((const float *)positions + (size_t)v * 3);
}

geo_status geo_mesh_builder_init(mesh_builder *b, const geo_allocator *allocator, uint64_t vertices, uint64_t faces,
                                 uint64_t corners, bool normals, bool uvs, uint64_t grid, bool weld,
                                 uint64_t weld_expected)
{
    const geo_allocator *a = allocator;
    memset(b, 0, sizeof *b);
    b->allocator = a;
    b->use_weld = weld;
    b->vertex_capacity = vertices;
    b->face_capacity = faces;
    b->index_capacity = corners;
    b->map_capacity = grid;
    b->pos = geo_alloc(a, (size_t)vertices * 12 + 12);
    b->normal_sum = normals ? geo_alloc(a, (size_t)vertices * 12 + 12) : NULL;
    b->uv = uvs ? geo_alloc(a, (size_t)vertices * 8 + 8) : NULL;
    b->idx = geo_alloc(a, (size_t)corners * 4 + 4);
    b->face_size = geo_alloc(a, (size_t)faces + 1);
    b->map = geo_alloc(a, (size_t)grid * 4 + 4);
    if (!b->pos || (normals && !b->normal_sum) || (uvs && !b->uv) || !b->idx || !b->face_size || !b->map)
        return geo_fail_oom();
    return weld ? geo_id_table_init(&b->weld, a, (size_t)weld_expected, welder_rehash, b->pos) : GEO_OK;
}

void geo_mesh_builder_free(mesh_builder *b)
{
    const geo_allocator *a = b->allocator;
    geo_free(a, b->pos, (size_t)b->vertex_capacity * 12 + 12);
    geo_free(a, b->normal_sum, (size_t)b->vertex_capacity * 12 + 12);
    geo_free(a, b->uv, (size_t)b->vertex_capacity * 8 + 8);
    geo_free(a, b->idx, (size_t)b->index_capacity * 4 + 4);
    geo_free(a, b->face_size, (size_t)b->face_capacity + 1);
    geo_free(a, b->map, (size_t)b->map_capacity * 4 + 4);
    if (b->weld.slots)
        geo_id_table_free(&b->weld);
    memset(b, 0, sizeof *b);
}

geo_status geo_mesh_builder_finish(mesh_builder *b, geo_mesh **out)
{
    geo_mesh *m;
    geo_status s = geo_mesh_create(b->allocator, &m);
    if (!s)
        s = geo_mesh_reserve(m, b->nv, b->nf, b->ni);
    if (!s)
        s = geo_mesh_add_vertices(m, b->nv, NULL);
    if (!s)
        s = geo_mesh_enable_attributes(m, (b->normal_sum ? GEO_ATTR_NORMAL : 0u) | (b->uv ? GEO_ATTR_UV : 0u));
    if (s) {
        geo_mesh_destroy(m);
        return s;
    }
    memcpy(m->positions, b->pos, (size_t)b->nv * 12);
    if (b->uv)
        memcpy(m->uvs, b->uv, (size_t)b->nv * 8);
    if (b->normal_sum)
        for (uint32_t v = 0; v < b->nv; v++) {
            const float *n = b->normal_sum + (size_t)v * 3;
            double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
            double inv = len > 0 ? 1.0 / len : 0.0;
            for (int d = 0; d < 3; d++)
                m->normals[(size_t)v * 3 + d] = (float)(n[d] * inv);
        }
    /* faces in runs of equal size, one bulk call each */
    uint32_t f = 0, c = 0;
    while (f < b->nf && !s) {
        uint32_t run = 1, size = b->face_size[f];
        while (f + run < b->nf && b->face_size[f + run] == size)
            run++;
        s = geo_mesh_add_faces(m, b->idx + c, run, size);
        f += run;
        c += run * size;
    }
    if (s) {
        geo_mesh_destroy(m);
        return s;
    }
    *out = m;
    return GEO_OK;
}


/* ---- mesh_writer ---------------------------------------------------------------- */

/* Output arrays are written once, front to back, right after allocation.
 * Fresh pages of a large block fault in one 4 KB page at a time, which on a
 * virtual machine costs more than computing their contents; transparent
 * huge pages make that one fault per 2 MB. Advised only for the C library's
 * allocator, whose blocks are plain anonymous memory. */
static void *output_alloc(const geo_allocator *a, size_t bytes)
{
    void *p = geo_alloc(a, bytes);
#if defined(MADV_HUGEPAGE)
    const uintptr_t huge = (uintptr_t)2 << 20;
    if (p && !a && bytes >= 4 * huge) {
        uintptr_t lo = ((uintptr_t)p + huge - 1) & ~(huge - 1), hi = ((uintptr_t)p + bytes) & ~(huge - 1);
        if (hi > lo)
            (void)madvise((void *)lo, (size_t)(hi - lo), MADV_HUGEPAGE);
    }
#endif
    return p;
}

geo_status geo_mesh_writer_init(mesh_writer *b, const geo_allocator *allocator, uint32_t vertices, uint32_t border,
                                bool normals, bool uvs)
{
    uint32_t faces = (uint32_t)b->nf, corners = (uint32_t)b->ni; /* checked by the caller */
    bool split = b->split_quads;
    memset(b, 0, sizeof *b);
    b->split_quads = split;
    b->border = border;
    b->allocator = allocator;
    geo_status s = geo_mesh_create(allocator, &b->mesh);
    if (s)
        return s;
    geo_mesh *m = b->mesh;
    /* replace create's small arrays by exactly sized ones; the capacities
     * keep describing them, so geo_mesh_destroy frees them on any path */
    geo_free(m->allocator, m->face_offsets, ((size_t)m->face_capacity + 1) * 4);
    m->face_capacity = faces;
    m->vertex_capacity = vertices;
    m->index_capacity = corners > 0 ? corners : 1;
    m->face_offsets = output_alloc(m->allocator, ((size_t)faces + 1) * 4);
    m->indices = output_alloc(m->allocator, (size_t)m->index_capacity * 4);
    m->positions = output_alloc(m->allocator, (size_t)vertices * 12);
    m->normals = normals ? output_alloc(m->allocator, (size_t)vertices * 12) : NULL;
    m->uvs = uvs ? output_alloc(m->allocator, (size_t)vertices * 8) : NULL;
    b->normal_sum = normals ? geo_alloc_zeroed(allocator, ((size_t)border * 3 + 3) * sizeof(double)) : NULL;
    b->written = geo_alloc_zeroed(allocator, (size_t)border + 1);
    if (!m->face_offsets || !m->indices || !m->positions || (normals && (!m->normals || !b->normal_sum)) ||
        (uvs && !m->uvs) || !b->written)
        return geo_fail_oom();
    m->face_offsets[0] = 0;
    return GEO_OK;
}

void geo_mesh_writer_free(mesh_writer *b)
{
    geo_mesh_destroy(b->mesh);
    geo_free(b->allocator, b->normal_sum, ((size_t)b->border * 3 + 3) * sizeof(double));
    geo_free(b->allocator, b->written, (size_t)b->border + 1);
    memset(b, 0, sizeof *b);
}

geo_status geo_mesh_writer_finish(mesh_writer *b, uint32_t vertices, geo_mesh **out)
{
    geo_mesh *m = b->mesh;
    if (b->normal_sum)
        for (uint32_t v = 0; v < b->border; v++) {
            const double *n = b->normal_sum + (size_t)v * 3;
            double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            double inv = len > 0 ? 1.0 / len : 0.0;
            for (int d = 0; d < 3; d++)
                m->normals[(size_t)v * 3 + d] = (float)(n[d] * inv);
        }
    m->vertex_count = vertices;
    m->face_count = (uint32_t)b->nf;
    *out = m;
    b->mesh = NULL;
    return GEO_OK;
}
