/* geo_mesh validity: the structural check every processing entry point
 * runs, and the topology report (degenerate and duplicate faces, boundary
 * and non-manifold edges and vertices, components, orientation). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geo/mesh.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/hash_table.h"
#include "internal/mesh_topology.h"
#include "internal/union_find.h"

geo_status geo_mesh_check(const geo_mesh *m)
{
    if (!m->face_offsets || m->face_offsets[0] != 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "mesh: face_offsets must start at 0");
    /* In 64 bits: an offset near 2^32 must not wrap round and pass. */
    for (uint32_t f = 0; f < m->face_count; f++) {
        if ((uint64_t)m->face_offsets[f + 1] < (uint64_t)m->face_offsets[f] + 3)
            return geo_fail(GEO_ERR_INVALID_DATA, "mesh: face %u has %lld corners (need at least 3)", f,
                            (long long)m->face_offsets[f + 1] - (long long)m->face_offsets[f]);
    }
    uint32_t ni = m->face_offsets[m->face_count];
    if ((ni && !m->indices) || (m->vertex_count && !m->positions))
        return geo_fail(GEO_ERR_INVALID_DATA, "mesh: index or position array missing");
    if (m->line_count && !m->line_offsets)
        return geo_fail(GEO_ERR_INVALID_DATA, "mesh: line_offsets missing");
    if (m->point_count && !m->point_indices)
        return geo_fail(GEO_ERR_INVALID_DATA, "mesh: point_indices missing");
    for (uint32_t i = 0; i < ni; i++)
        if (m->indices[i] >= m->vertex_count) {
            /* locate the face for the message */
            uint32_t lo = 0, hi = m->face_count;
            while (hi - lo > 1) {
                uint32_t mid = (lo + hi) / 2;
                if (m->face_offsets[mid] <= i)
                    lo = mid;
                else
                    hi = mid;
            }
            return geo_fail(GEO_ERR_INVALID_DATA, "mesh: face %u: vertex index %u out of range (%u vertices)",
                            lo, m->indices[i], m->vertex_count);
        }
    for (size_t i = 0; i < (size_t)m->vertex_count * 3; i++)
        if (!isfinite(m->positions[i]))
            return geo_fail(GEO_ERR_INVALID_DATA, "mesh: vertex %u has a non-finite coordinate",
                            (uint32_t)(i / 3));
    if (m->line_count && m->line_offsets[0] != 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "mesh: line_offsets must start at 0");
    for (uint32_t l = 0; l < m->line_count; l++)
        if (m->line_offsets[l + 1] < m->line_offsets[l])
            return geo_fail(GEO_ERR_INVALID_DATA, "mesh: line %u has a negative vertex count", l);
    for (uint32_t l = 0; l < m->line_count; l++)
        for (uint32_t i = m->line_offsets[l]; i < m->line_offsets[l + 1]; i++)
            if (m->line_indices[i] >= m->vertex_count)
                return geo_fail(GEO_ERR_INVALID_DATA, "mesh: line %u: vertex index %u out of range", l,
                                m->line_indices[i]);
    for (uint32_t p = 0; p < m->point_count; p++)
        if (m->point_indices[p] >= m->vertex_count)
            return geo_fail(GEO_ERR_INVALID_DATA, "mesh: point %u: vertex index %u out of range", p,
                            m->point_indices[p]);
    return GEO_OK;
}

static int compare_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

static void sort_u32(uint32_t *v, uint32_t n)
{
    if (n > 24) {
        qsort(v, n, sizeof *v, compare_u32);
        return;
    }
    for (uint32_t i = 1; i < n; i++) {
        uint32_t x = v[i];
        uint32_t j = i;
        while (j > 0 && v[j - 1] > x) {
            v[j] = v[j - 1];
            j--;
        }
        v[j] = x;
    }
}

static uint32_t face_sorted(const geo_mesh *m, uint32_t f, uint32_t *out)
{
    uint32_t n = geo_mesh_face_size(m, f);
    memcpy(out, geo_mesh_face(m, f), (size_t)n * 4);
    sort_u32(out, n);
    return n;
}

static uint32_t face_set_hash(const uint32_t *sorted, uint32_t n)
{
    uint64_t h = 0x452821e638d01377ULL ^ n;
    for (uint32_t i = 0; i < n; i++)
        h = (h ^ sorted[i]) * 0x9e3779b97f4a7c15ULL;
    return (uint32_t)(hash_mix(h) >> 32);
}

/* Degenerate faces (repeated corner or zero vector area) and faces with the
 * same sorted corner list as an earlier face. Duplicates share their
 * smallest vertex, so faces are bucketed on it (a counting sort whose
 * writes follow the mesh's own locality, unlike a global hash table whose
 * every probe is a cache miss) and each bucket is sorted by a hash of the
 * corner list; equal hashes are then compared in full. `offsets` (vertex
 * count + 1) and `spare` (spare_slots) are scratch memory the caller has
 * finished with. */
static geo_status count_degenerate_and_duplicate(const geo_mesh *m, geo_mesh_report *out, uint32_t *offsets,
                                                 uint64_t *spare, size_t spare_slots)
{
    const geo_allocator *a = m->allocator;
    const uint32_t nv = m->vertex_count, nf = m->face_count;
    uint32_t max_n = 3;
    for (uint32_t f = 0; f < nf; f++)
        if (geo_mesh_face_size(m, f) > max_n)
            max_n = geo_mesh_face_size(m, f);
    uint32_t *sorted = geo_alloc_array(a, (uint64_t)max_n * 2, 4);
    uint64_t *entries = spare_slots >= nf ? spare : geo_alloc_array(a, nf, 8);
    if (!sorted || !entries) {
        geo_free_array(a, sorted, (uint64_t)max_n * 2, 4);
        if (entries != spare)
            geo_free_array(a, entries, nf, 8);
        return geo_fail_oom();
    }
    uint32_t *other = sorted + max_n;

    memset(offsets, 0, ((size_t)nv + 1) * 4);
    for (uint32_t f = 0; f < nf; f++) {
        uint32_t n = face_sorted(m, f, sorted);
        bool repeated = false;
        for (uint32_t i = 0; i + 1 < n; i++)
            repeated |= sorted[i] == sorted[i + 1];
        double area[3];
        face_vector_area(m->positions, geo_mesh_face(m, f), n, area);
        if (repeated || (area[0] == 0 && area[1] == 0 && area[2] == 0))
            out->degenerate_faces++;
        offsets[sorted[0] + 1]++;
    }
    for (uint32_t v = 0; v < nv; v++)
        offsets[v + 1] += offsets[v];
    for (uint32_t f = 0; f < nf; f++) {
        uint32_t n = face_sorted(m, f, sorted);
        entries[offsets[sorted[0]]++] = ((uint64_t)face_set_hash(sorted, n) << 32) | f;
    }
    memmove(offsets + 1, offsets, (size_t)nv * 4);
    offsets[0] = 0;

    for (uint32_t v = 0; v < nv; v++) {
        uint32_t b = offsets[v], e = offsets[v + 1];
        if (e - b < 2)
            continue;
        geo_sort_u64(entries + b, e - b);
        while (b < e) {
            uint32_t run = key_run_end(entries, b, e);
            /* Within a run faces ascend, so "an earlier face" is an earlier entry. */
            for (uint32_t i = b + 1; i < run; i++) {
                uint32_t f = (uint32_t)entries[i];
                uint32_t n = face_sorted(m, f, sorted);
                for (uint32_t j = b; j < i; j++) {
                    uint32_t g = (uint32_t)entries[j];
                    if (geo_mesh_face_size(m, g) == n && (face_sorted(m, g, other), 1) &&
                        memcmp(sorted, other, (size_t)n * 4) == 0) {
                        out->duplicate_faces++;
                        break;
                    }
                }
            }
            b = run;
        }
    }
    geo_free_array(a, sorted, (uint64_t)max_n * 2, 4);
    if (entries != spare)
        geo_free_array(a, entries, nf, 8);
    return GEO_OK;
}

/* Edges. Two faces sharing an edge join their corners at both endpoints
 * into one fan (fan[] is a union-find over corners); a vertex whose corners
 * end up in several fans is a non-manifold ("bow-tie") vertex. Edges used
 * by 3+ faces join nothing, so their endpoints are non-manifold too. */
static void count_edges_join_fans(const geo_mesh *m, const corner_ring *ring, const edge_buckets *eb, uint32_t *fan,
                                  geo_mesh_report *out)
{
    const uint32_t nv = m->vertex_count, ni = m->face_offsets[m->face_count];
    const uint32_t *idx = m->indices;
    for (uint32_t c = 0; c < ni; c++)
        fan[c] = c;
    for (uint32_t u = 0; u < nv; u++) {
        uint32_t b = eb->offsets[u], e = eb->offsets[u + 1];
        while (b < e) {
            uint32_t run = key_run_end(eb->entries, b, e);
            uint32_t uses = run - b;
            out->edges++;
            if (uses == 1) {
                out->boundary_edges++;
            } else if (uses == 2) {
                uint32_t c1 = (uint32_t)eb->entries[b], c2 = (uint32_t)eb->entries[b + 1];
                bool forward1 = idx[c1] == u, forward2 = idx[c2] == u;
                if (forward1 == forward2) {
                    out->inconsistent_edges++;
                    geo_uf_union(fan, c1, c2);
                    geo_uf_union(fan, ring_next(ring, c1), ring_next(ring, c2));
                } else {
                    geo_uf_union(fan, c1, ring_next(ring, c2));
                    geo_uf_union(fan, ring_next(ring, c1), c2);
                }
            } else {
                out->nonmanifold_edges++;
            }
            b = run;
        }
    }
}

/* Fans per vertex (0, 1 or "2 or more") into fans_at; counts the
 * non-manifold and unreferenced vertices and returns the referenced ones. */
static uint32_t count_fans(const geo_mesh *m, const uint32_t *fan, uint8_t *fans_at, geo_mesh_report *out)
{
    const uint32_t nv = m->vertex_count, ni = m->face_offsets[m->face_count];
    const uint32_t *idx = m->indices;
    memset(fans_at, 0, nv);
    for (uint32_t c = 0; c < ni; c++)
        if (fan[c] == c && fans_at[idx[c]] < 2)
            fans_at[idx[c]]++;
    uint32_t referenced = 0;
    for (uint32_t v = 0; v < nv; v++) {
        referenced += fans_at[v] != 0;
        out->nonmanifold_vertices += fans_at[v] > 1;
    }
    out->unreferenced_vertices = nv - referenced;
    return referenced;
}

/* Components: faces connected through shared vertices (component[] a
 * union-find over vertices). */
static void count_components(const geo_mesh *m, const uint8_t *fans_at, uint32_t *component, geo_mesh_report *out)
{
    const uint32_t nv = m->vertex_count, nf = m->face_count;
    const uint32_t *idx = m->indices;
    for (uint32_t v = 0; v < nv; v++)
        component[v] = v;
    for (uint32_t f = 0; f < nf; f++) {
        uint32_t b = m->face_offsets[f], e = m->face_offsets[f + 1];
        for (uint32_t c = b + 1; c < e; c++)
            geo_uf_union(component, idx[b], idx[c]);
    }
    for (uint32_t v = 0; v < nv; v++)
        out->components += fans_at[v] != 0 && component[v] == v;
}

geo_status geo_mesh_validate(const geo_mesh *m, geo_mesh_report *out)
{
    memset(out, 0, sizeof *out);
    geo_status s = geo_mesh_check(m);
    if (s)
        return s;
    const geo_allocator *a = m->allocator;
    const uint32_t nv = m->vertex_count, nf = m->face_count, ni = m->face_offsets[nf];
    out->vertices = nv;
    out->faces = nf;

    corner_ring ring;
    s = geo_corner_ring_build(m, &ring);
    if (s)
        return s;
    uint32_t *fan = geo_alloc_array(a, ni, 4);           /* union-find over corners */
    uint32_t *component = NULL;                        /* union-find over vertices */
    bool component_in_fan = false;
    uint8_t *fans_at = geo_alloc_array(a, nv, 1);        /* 0, 1 or "2 or more" */
    edge_buckets eb = {0, NULL, NULL, 0};
    if (!fan || !fans_at)
        s = geo_fail_oom();
    /* half-edges bucketed into edges */
    if (!s)
        s = geo_edge_buckets_build(m, &ring, NULL, nv, &eb);
    if (s)
        goto done;
    /* edge counts, and the fans around each vertex */
    count_edges_join_fans(m, &ring, &eb, fan, out);
    uint32_t referenced = count_fans(m, fan, fans_at, out);
    /* components; the corner union-find is done with, so its memory serves
     * when large enough */
    if (ni >= nv) {
        component = fan;
        component_in_fan = true;
    } else if (!(component = geo_alloc_array(a, nv, 4))) {
        s = geo_fail_oom();
        goto done;
    }
    count_components(m, fans_at, component, out);
    /* degenerate and duplicate faces */
    s = count_degenerate_and_duplicate(m, out, eb.offsets, eb.entries, eb.count);
    if (s)
        goto done;
    out->euler = (int64_t)referenced - (int64_t)out->edges + (int64_t)nf;
    out->closed = out->boundary_edges == 0 && out->nonmanifold_edges == 0;
    out->manifold = out->nonmanifold_edges == 0 && out->nonmanifold_vertices == 0;
    out->oriented = out->inconsistent_edges == 0;
done:
    geo_edge_buckets_free(m, &eb);
    geo_corner_ring_free(m, &ring);
    geo_free_array(a, fan, ni, 4);
    if (!component_in_fan)
        geo_free_array(a, component, nv, 4);
    geo_free_array(a, fans_at, nv, 1);
    if (s) {
        uint32_t v = out->vertices, f = out->faces;
        memset(out, 0, sizeof *out);
        out->vertices = v;
        out->faces = f;
    }
    return s;
}
