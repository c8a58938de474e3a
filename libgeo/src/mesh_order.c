/* Triangle order for the post-transform vertex cache (Forsyth 2006) and
 * vertex order for fetch locality.
 *
 * Forsyth's scoring: a vertex in the simulated LRU cache scores by its
 * position (the three of the last triangle a flat 0.75, deeper entries
 * decaying as (1 - (pos - 3) / (size - 3))^1.5), plus a valence boost
 * 2 / sqrt(remaining triangles) so vertices with few triangles left are
 * finished off instead of being left as stragglers. A triangle scores the
 * sum of its corners. After each emitted triangle only the cache's vertices
 * change score, so only their triangles are rescored, and the best of those
 * is drawn next; the work per triangle is bounded by the cache size times
 * the valence, which is what makes the method linear. When no cached vertex
 * has a triangle left (a dead end) the next undrawn triangle in input order
 * continues, which keeps the scan over the input linear too.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geo/mesh_order.h"
#include "internal/alloc.h"
#include "internal/error.h"

enum { CACHE_SIZE_DEFAULT = 32, CACHE_SIZE_MIN = 4, CACHE_SIZE_MAX = 64, VALENCE_TABLE = 32 };

geo_vertex_cache_options geo_vertex_cache_options_default(void)
{
    geo_vertex_cache_options o;
    memset(&o, 0, sizeof o);
    o.cache_size = CACHE_SIZE_DEFAULT;
    return o;
}

static geo_status check_indices(const char *what, const uint32_t *indices, size_t index_count, size_t vertex_count)
{
    if (index_count % 3 != 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: %zu indices is not a whole number of triangles", what,
                        index_count);
    if (vertex_count > UINT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "%s: %zu vertices exceed 32-bit indices", what, vertex_count);
    if (index_count / 3 > UINT32_MAX / 4)
        return geo_fail(GEO_ERR_LIMIT, "%s: %zu triangles are too many", what, index_count / 3);
    for (size_t i = 0; i < index_count; i++)
        if (indices[i] >= vertex_count)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: index %u at position %zu out of range (%zu vertices)", what,
                            indices[i], i, vertex_count);
    return GEO_OK;
}

/* Forsyth's constants, precomputed per cache position and live valence. */
typedef struct score_tables {
    float position[CACHE_SIZE_MAX + 4]; /* index 0: not in the cache */
    float valence[VALENCE_TABLE];
} score_tables;

static void make_tables(score_tables *t, uint32_t cache_size)
{
    t->position[0] = 0.0f;
    for (uint32_t p = 0; p < cache_size; p++) {
        float s;
        if (p < 3) {
            s = 0.75f;
        } else {
            float x = 1.0f - (float)(p - 3) / (float)(cache_size - 3);
            s = x * sqrtf(x); /* x^1.5 */
        }
        t->position[p + 1] = s;
    }
    for (uint32_t p = cache_size; p < CACHE_SIZE_MAX + 3; p++)
        t->position[p + 1] = 0.0f;
    t->valence[0] = -1.0f; /* nothing left to draw: never pick it */
    for (uint32_t v = 1; v < VALENCE_TABLE; v++)
        t->valence[v] = 2.0f / sqrtf((float)v);
}

static inline float vertex_score(const score_tables *t, int32_t cache_position, uint32_t live)
{
    if (live == 0)
        return -1.0f;
    float valence = live < VALENCE_TABLE ? t->valence[live] : 2.0f / sqrtf((float)live);
    return t->position[cache_position + 1] + valence;
}

/* geo_mesh_optimize_vertex_cache with its scratch from `al`, so a mesh's
 * reordering allocates through the mesh's allocator. */
static geo_status optimize_vertex_cache(const geo_allocator *al, uint32_t *destination, const uint32_t *indices,
                                        size_t index_count, size_t vertex_count,
                                        const geo_vertex_cache_options *options, uint32_t *triangle_order)
{
    geo_status s = check_indices("vertex cache order", indices, index_count, vertex_count);
    if (s)
        return s;
    uint32_t cache_size = options && options->cache_size ? options->cache_size : CACHE_SIZE_DEFAULT;
    if (cache_size < CACHE_SIZE_MIN || cache_size > CACHE_SIZE_MAX)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "vertex cache order: cache size %u outside %d..%d", cache_size,
                        CACHE_SIZE_MIN, CACHE_SIZE_MAX);
    const size_t triangles = index_count / 3;
    if (triangles == 0)
        return GEO_OK;
    const size_t nv = vertex_count;

    /* Per vertex: its triangles (CSR, live ones first), live count, cache
     * position (-1 outside) and score. Per triangle: score, drawn flag. */
    const size_t vertex_bytes = (nv + 1) * 4, index_bytes = index_count * 4;
    uint32_t *offsets = geo_alloc(al, vertex_bytes);
    uint32_t *live = geo_alloc(al, vertex_bytes);
    uint32_t *adjacency = geo_alloc(al, index_bytes);
    int32_t *position = geo_alloc(al, vertex_bytes);
    float *vscore = geo_alloc(al, vertex_bytes);
    float *tscore = geo_alloc(al, triangles * sizeof *tscore);
    unsigned char *drawn = geo_alloc(al, triangles);
    uint32_t *out = destination == indices ? geo_alloc(al, index_bytes) : destination;
    if (offsets)
        memset(offsets, 0, vertex_bytes);
    if (live)
        memset(live, 0, vertex_bytes);
    if (drawn)
        memset(drawn, 0, triangles);
    if (!offsets || !live || !adjacency || !position || !vscore || !tscore || !drawn || !out) {
        s = geo_fail_oom();
        goto done;
    }
    for (size_t i = 0; i < index_count; i++)
        live[indices[i]]++;
    uint32_t sum = 0;
    for (size_t v = 0; v < nv; v++) {
        offsets[v] = sum;
        sum += live[v];
    }
    offsets[nv] = sum;
    {
        /* Filled by counting down, so each vertex's list ends up in input order. */
        uint32_t *fill = (uint32_t *)position; /* a cursor per vertex until the positions are set */
        for (size_t v = 0; v < nv; v++)
            fill[v] = offsets[v];
        for (size_t t = 0; t < triangles; t++)
            for (int k = 0; k < 3; k++)
                adjacency[fill[indices[3 * t + k]]++] = (uint32_t)t;
    }
    score_tables tables;
    make_tables(&tables, cache_size);
    for (size_t v = 0; v < nv; v++) {
        position[v] = -1;
        vscore[v] = vertex_score(&tables, -1, live[v]);
    }
    for (size_t t = 0; t < triangles; t++) {
        const uint32_t *c = indices + 3 * t;
        tscore[t] = vscore[c[0]] + vscore[c[1]] + vscore[c[2]];
    }

    /* The cache holds up to cache_size entries plus the three a new
     * triangle pushes in front; the tail past cache_size is evicted. */
    uint32_t cache[2][CACHE_SIZE_MAX + 3];
    uint32_t cache_count = 0, which = 0;
    size_t dead_end_cursor = 0;
    /* Forsyth starts from the globally best triangle; on a fresh mesh that
     * is one with low-valence corners (a boundary or a corner of the mesh). */
    size_t current = 0;
    for (size_t t = 1; t < triangles; t++)
        if (tscore[t] > tscore[current])
            current = t;
    for (size_t emitted = 0; emitted < triangles; emitted++) {
        const uint32_t *c = indices + 3 * current;
        memcpy(out + 3 * emitted, c, 3 * sizeof *c);
        if (triangle_order)
            triangle_order[emitted] = (uint32_t)current;
        drawn[current] = 1;
        /* Take the triangle out of its corners' live lists (swap with the
         * last live entry; the lists' tails hold the drawn ones). */
        for (int k = 0; k < 3; k++) {
            uint32_t v = c[k];
            uint32_t *list = adjacency + offsets[v];
            uint32_t n = live[v];
            for (uint32_t i = 0; i < n; i++)
                if (list[i] == (uint32_t)current) {
                    list[i] = list[n - 1];
                    list[n - 1] = (uint32_t)current;
                    break;
                }
            live[v] = n - 1;
        }
        /* LRU update: the triangle's corners move to the front. */
        uint32_t *next = cache[which ^ 1u];
        uint32_t next_count = 0;
        for (int k = 0; k < 3; k++)
            next[next_count++] = c[k];
        const uint32_t *prev = cache[which];
        for (uint32_t i = 0; i < cache_count; i++) {
            uint32_t v = prev[i];
            if (v != c[0] && v != c[1] && v != c[2])
                next[next_count++] = v;
        }
        which ^= 1u;
        /* Rescore the cache's vertices (evicted ones too), carry the change
         * into their live triangles and find the best of them. */
        float best_score = -1e30f;
        size_t best = SIZE_MAX;
        for (uint32_t i = 0; i < next_count; i++) {
            uint32_t v = next[i];
            int32_t pos = i < cache_size ? (int32_t)i : -1;
            position[v] = pos;
            float score = vertex_score(&tables, pos, live[v]);
            float delta = score - vscore[v];
            vscore[v] = score;
            const uint32_t *list = adjacency + offsets[v];
            for (uint32_t j = 0; j < live[v]; j++) {
                uint32_t t = list[j];
                float ts = tscore[t] + delta;
                tscore[t] = ts;
                if (ts > best_score) {
                    best_score = ts;
                    best = t;
                }
            }
        }
        cache_count = next_count < cache_size ? next_count : cache_size;
        if (emitted + 1 == triangles)
            break;
        if (best == SIZE_MAX) {
            while (dead_end_cursor < triangles && drawn[dead_end_cursor])
                dead_end_cursor++;
            best = dead_end_cursor;
        }
        current = best;
    }
    if (out != destination)
        memcpy(destination, out, index_count * sizeof *out);
done:
    if (out != destination)
        geo_free(al, out, index_bytes);
    geo_free(al, offsets, vertex_bytes);
    geo_free(al, live, vertex_bytes);
    geo_free(al, adjacency, index_bytes);
    geo_free(al, position, vertex_bytes);
    geo_free(al, vscore, vertex_bytes);
    geo_free(al, tscore, triangles * sizeof *tscore);
    geo_free(al, drawn, triangles);
    return s;
}

geo_status geo_mesh_optimize_vertex_cache(uint32_t *destination, const uint32_t *indices, size_t index_count,
                                          size_t vertex_count, const geo_vertex_cache_options *options,
                                          uint32_t *triangle_order)
{
    return optimize_vertex_cache(NULL, destination, indices, index_count, vertex_count, options, triangle_order);
}

geo_status geo_mesh_optimize_vertex_fetch_remap(uint32_t *remap, uint32_t *indices, size_t index_count,
                                                size_t vertex_count, size_t *unique_count)
{
    geo_status s = check_indices("vertex fetch order", indices, index_count, vertex_count);
    if (s)
        return s;
    for (size_t v = 0; v < vertex_count; v++)
        remap[v] = GEO_ORDER_UNUSED;
    uint32_t next = 0;
    for (size_t i = 0; i < index_count; i++) {
        uint32_t v = indices[i];
        if (remap[v] == GEO_ORDER_UNUSED)
            remap[v] = next++;
        indices[i] = remap[v];
    }
    if (unique_count)
        *unique_count = next;
    return GEO_OK;
}

void geo_vertex_buffer_remap(void *destination, const void *source, size_t vertex_count, size_t element_size,
                             const uint32_t *remap)
{
    unsigned char *dst = destination;
    const unsigned char *src = source;
    for (size_t v = 0; v < vertex_count; v++)
        if (remap[v] != GEO_ORDER_UNUSED)
            memcpy(dst + (size_t)remap[v] * element_size, src + v * element_size, element_size);
}

geo_status geo_vertex_cache_analyze(const uint32_t *indices, size_t index_count, size_t vertex_count,
                                    uint32_t cache_size, geo_vertex_cache_stats *stats)
{
    memset(stats, 0, sizeof *stats);
    geo_status s = check_indices("vertex cache analysis", indices, index_count, vertex_count);
    if (s)
        return s;
    if (cache_size == 0)
        cache_size = 16;
    /* A FIFO as timestamps: vertex v is cached while fewer than cache_size
     * misses happened since it was last loaded. Misses never exceed the
     * index count, which check_indices keeps below 2^32 - 1. */
    uint32_t *loaded = malloc((vertex_count + 1) * sizeof *loaded);
    if (!loaded)
        return geo_fail_oom();
    const uint32_t never = UINT32_MAX;
    for (size_t v = 0; v < vertex_count; v++)
        loaded[v] = never;
    uint32_t misses = 0;
    size_t used = 0;
    for (size_t i = 0; i < index_count; i++) {
        uint32_t v = indices[i];
        if (loaded[v] == never)
            used++;
        if (loaded[v] == never || misses - loaded[v] >= cache_size) {
            loaded[v] = misses;
            misses++;
        }
    }
    free(loaded);
    stats->vertices_transformed = misses;
    stats->acmr = index_count ? (double)misses / (double)(index_count / 3) : 0.0;
    stats->atvr = used ? (double)misses / (double)used : 0.0;
    return GEO_OK;
}

/* One range of faces [first, last) of a triangle mesh in cache order. */
static geo_status order_range(geo_mesh *mesh, uint32_t first, uint32_t last, const geo_vertex_cache_options *options,
                              uint32_t *order, uint32_t *scratch)
{
    size_t n = (size_t)(last - first);
    uint32_t *tri = mesh->indices + 3 * (size_t)first;
    geo_status s = optimize_vertex_cache(mesh->allocator, tri, tri, 3 * n, mesh->vertex_count, options, order);
    if (s)
        return s;
    uint32_t *per_face[2] = {mesh->face_materials, mesh->face_smoothing};
    for (int a = 0; a < 2; a++) {
        if (!per_face[a])
            continue;
        uint32_t *values = per_face[a] + first;
        for (size_t i = 0; i < n; i++)
            scratch[i] = values[order[i]];
        memcpy(values, scratch, n * sizeof *values);
    }
    return GEO_OK;
}

static int compare_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

geo_status geo_mesh_optimize_order(geo_mesh *mesh, const geo_vertex_cache_options *options)
{
    geo_status s = geo_mesh_check(mesh);
    if (s)
        return s;
    const uint32_t faces = mesh->face_count;
    if ((uint64_t)mesh->face_offsets[faces] != 3ull * faces)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "mesh order: the mesh has polygons other than triangles "
                                                  "(triangulate it first)");
    if (faces == 0)
        return GEO_OK;
    const geo_allocator *al = mesh->allocator;
    const size_t nv = mesh->vertex_count;
    /* Faces only move within ranges no group boundary crosses, so every
     * group keeps exactly its faces. */
    size_t cut_count = 2 + 2 * (size_t)mesh->group_count;
    const size_t scratch_bytes = ((size_t)faces > nv ? (size_t)faces : nv) * 4 * sizeof(uint32_t) + 4;
    uint32_t *cuts = geo_alloc(al, cut_count * sizeof *cuts);
    uint32_t *order = geo_alloc(al, (size_t)faces * sizeof *order);
    uint32_t *scratch = geo_alloc(al, scratch_bytes);
    uint32_t *remap = geo_alloc(al, (nv + 1) * sizeof *remap);
    float *moved = NULL;
    if (!cuts || !order || !scratch || !remap) {
        s = geo_fail_oom();
        goto done;
    }
    size_t k = 0;
    cuts[k++] = 0;
    cuts[k++] = faces;
    for (uint32_t g = 0; g < mesh->group_count; g++) {
        uint64_t a = mesh->groups[g].first_face, b = a + mesh->groups[g].face_count;
        cuts[k++] = a < faces ? (uint32_t)a : faces;
        cuts[k++] = b < faces ? (uint32_t)b : faces;
    }
    qsort(cuts, k, sizeof *cuts, compare_u32);
    for (size_t i = 0; i + 1 < k && !s; i++)
        if (cuts[i + 1] > cuts[i])
            s = order_range(mesh, cuts[i], cuts[i + 1], options, order, scratch);
    if (s)
        goto done;

    /* Vertex fetch order; vertices only polylines or points use, or none,
     * follow in their old order. */
    size_t used = 0;
    s = geo_mesh_optimize_vertex_fetch_remap(remap, mesh->indices, 3 * (size_t)faces, nv, &used);
    if (s)
        goto done;
    uint32_t next = (uint32_t)used;
    for (size_t v = 0; v < nv; v++)
        if (remap[v] == GEO_ORDER_UNUSED)
            remap[v] = next++;
    uint32_t line_corners = mesh->line_count ? mesh->line_offsets[mesh->line_count] : 0;
    for (uint32_t i = 0; i < line_corners; i++)
        mesh->line_indices[i] = remap[mesh->line_indices[i]];
    for (uint32_t i = 0; i < mesh->point_count; i++)
        mesh->point_indices[i] = remap[mesh->point_indices[i]];
    moved = geo_alloc(al, geo_array_bytes(nv, 4 * sizeof(float)));
    if (!moved) {
        s = geo_fail_oom();
        goto done;
    }
    struct {
        void *data;
        size_t size;
    } attributes[] = {{mesh->positions, 3 * sizeof(float)}, {mesh->normals, 3 * sizeof(float)},
                      {mesh->uvs, 2 * sizeof(float)},       {mesh->colors, 4 * sizeof(float)},
                      {mesh->vertex_origin, sizeof(uint32_t)}};
    for (size_t a = 0; a < sizeof attributes / sizeof attributes[0]; a++) {
        if (!attributes[a].data)
            continue;
        geo_vertex_buffer_remap(moved, attributes[a].data, nv, attributes[a].size, remap);
        memcpy(attributes[a].data, moved, nv * attributes[a].size);
    }
done:
    geo_free(al, moved, geo_array_bytes(nv, 4 * sizeof(float)));
    geo_free(al, cuts, cut_count * sizeof *cuts);
    geo_free(al, order, (size_t)faces * sizeof *order);
    geo_free(al, scratch, scratch_bytes);
    geo_free(al, remap, (nv + 1) * sizeof *remap);
    return s;
}
