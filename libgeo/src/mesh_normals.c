/* geo_mesh normals: per face, and per vertex smooth or split at creases,
 * weighted by area, angle or neither. */
#include <math.h>
#include <string.h>

#include "geo/mesh.h"
#include "geo/vecmath.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/hash_table.h"
#include "internal/mesh_topology.h"
#include "internal/union_find.h"

geo_normal_options geo_normal_options_default(void)
{
    geo_normal_options o;
    memset(&o, 0, sizeof o);
    return o;
}

void geo_mesh_face_normals(const geo_mesh *m, float *out)
{
    for (uint32_t f = 0; f < m->face_count; f++) {
        double n[3];
        face_vector_area(m->positions, geo_mesh_face(m, f), geo_mesh_face_size(m, f), n);
        double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int k = 0; k < 3; k++)
            out[(size_t)f * 3 + k] = len > 0 ? (float)(n[k] / len) : 0.0f;
    }
}

/* For each vertex, the first vertex with the same position (by value, so
 * -0 == +0). Normals are shared through positions rather than indices:
 * vertices split only for a uv or colour seam must still shade alike. */
static uint64_t position_rehash(const void *context, uint32_t v)
{
    const float *p = (const float *)context + (size_t)v * 3;
    uint32_t w[3] = {float_key(p[0]), float_key(p[1]), float_key(p[2])};
    return hash_words(w, 3);
}

static geo_status position_representatives(const geo_mesh *m, uint32_t *rep)
{
    id_table table;
    geo_status s = geo_id_table_init(&table, m->allocator, m->vertex_count, position_rehash, m->positions);
    if (s)
        return s;
    for (uint32_t v = 0; v < m->vertex_count && !s; v++) {
        if (v + LOOKAHEAD < m->vertex_count)
            GEO_PREFETCH(&table.slots[(size_t)position_rehash(m->positions, v + LOOKAHEAD) & table.mask]);
        const float *p = m->positions + (size_t)v * 3;
        uint32_t w[3] = {float_key(p[0]), float_key(p[1]), float_key(p[2])};
        uint64_t h = hash_words(w, 3);
        size_t i = (size_t)h & table.mask;
        uint32_t found = UINT32_MAX;
        for (; table.slots[i] != ID_EMPTY; i = (i + 1) & table.mask) {
            uint64_t e = table.slots[i];
            if (!slot_tag_matches(e, h))
                continue;
            const float *q = m->positions + (size_t)slot_id(e) * 3;
            if (q[0] == p[0] && q[1] == p[1] && q[2] == p[2]) {
                found = slot_id(e);
                break;
            }
        }
        if (found != UINT32_MAX) {
            rep[v] = found;
        } else {
            rep[v] = v;
            s = id_table_insert_at(&table, i, h, v);
        }
    }
    geo_id_table_free(&table);
    return s;
}

/* Per face: unit normal and area. */
typedef struct face_frame {
    float n[3];
    float area;
} face_frame;

static inline void face_frame_of(const geo_mesh *m, uint32_t f, face_frame *out)
{
    double n[3];
    face_vector_area(m->positions, geo_mesh_face(m, f), geo_mesh_face_size(m, f), n);
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; k++)
        out->n[k] = len > 0 ? (float)(n[k] / len) : 0.0f;
    out->area = (float)(0.5 * len);
}

/* Weight of the face's normal at corner i: its area, the corner angle
 * (Thürmer and Wüthrich's "mean weighted by angle", which does not depend on
 * how the surface is tessellated around the vertex) or 1. */
static float corner_weight(const geo_mesh *m, geo_normal_weight weight, const face_frame *fr,
                           const uint32_t *c, uint32_t n, uint32_t i)
{
    if (weight == GEO_NORMAL_WEIGHT_AREA)
        return fr->area;
    if (weight == GEO_NORMAL_WEIGHT_UNIFORM)
        return 1.0f;
    const float *p = m->positions;
    geo_vec3 v = geo_v3_load(p + (size_t)c[i] * 3);
    geo_vec3 a = geo_v3_sub(geo_v3_load(p + (size_t)c[i ? i - 1 : n - 1] * 3), v);
    geo_vec3 b = geo_v3_sub(geo_v3_load(p + (size_t)c[i + 1 < n ? i + 1 : 0] * 3), v);
    /* atan2 of |a x b| and a.b stays accurate for angles near 0 and pi. */
    return atan2f(geo_v3_length(geo_v3_cross(a, b)), geo_v3_dot(a, b));
}

static inline bool vec_is_zero(const float *v) { return v[0] == 0 && v[1] == 0 && v[2] == 0; }

static void store_unit(float *dst, const float *v)
{
    geo_vec3 n = geo_v3_normalize(geo_v3_load(v));
    geo_v3_store(n, dst);
}

/* Smooth normals shared by all vertices at one position. */
static geo_status normals_smooth(geo_mesh *m, geo_normal_weight weight, const uint32_t *rep)
{
    float *acc = m->normals;
    memset(acc, 0, (size_t)m->vertex_count * 12);
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t n = geo_mesh_face_size(m, f);
        face_frame frame;
        face_frame_of(m, f, &frame);
        for (uint32_t i = 0; i < n; i++) {
            float w = corner_weight(m, weight, &frame, c, n, i);
            float *d = acc + (size_t)rep[c[i]] * 3;
            d[0] += w * frame.n[0];
            d[1] += w * frame.n[1];
            d[2] += w * frame.n[2];
        }
    }
    for (uint32_t v = 0; v < m->vertex_count; v++)
        if (rep[v] == v)
            store_unit(acc + (size_t)v * 3, acc + (size_t)v * 3);
    for (uint32_t v = 0; v < m->vertex_count; v++)
        if (rep[v] != v)
            memcpy(acc + (size_t)v * 3, acc + (size_t)rep[v] * 3, 12);
    return GEO_OK;
}

/* Normals with creases. Around each position the corners of its faces are
 * joined across every edge shared by exactly two faces whose normals are at
 * most the crease angle apart (a union-find over corners); each resulting
 * cluster of corners is one smooth sheet and gets one normal. A vertex whose
 * corners fall into several clusters is split, one copy per cluster, so both
 * sides of a crease stay sharp. Fans that touch only at the vertex (a
 * bow-tie) or across a non-manifold edge are separate sheets and get their
 * own copies too. Corners of degenerate faces (no normal) join the vertex's
 * first real cluster rather than getting a zero normal. */
static geo_status normals_creased(geo_mesh *m, geo_normal_weight weight, const face_frame *frames,
                                  const uint32_t *rep, float crease_degrees)
{
    const geo_allocator *a = m->allocator;
    const uint32_t nv = m->vertex_count, nf = m->face_count, ni = m->face_offsets[nf];
    uint32_t *idx = m->indices;
    const bool triangles = ni == (uint64_t)nf * 3;
    const float cos_crease = cosf(crease_degrees * (float)(3.14159265358979323846 / 180.0));
    geo_status s = GEO_OK;
    corner_ring ring = {NULL, ni};
    s = geo_corner_ring_build(m, &ring);
    if (s)
        return s;
    uint32_t *cluster = geo_alloc_array(a, ni, 4);
    uint32_t *corner_face = triangles ? NULL : geo_alloc_array(a, ni, 4);
    uint32_t *vertex_start = NULL, *vertex_corners = NULL;
    float *acc = NULL;
    uint32_t *stamp = NULL, *assign = NULL, clusters = 0;
    void *block = NULL; /* vertex_corners, acc, stamp, assign */
    size_t block_bytes = 0;
    edge_buckets eb = {0, NULL, NULL, 0};
    if (!cluster || (!triangles && !corner_face)) {
        s = geo_fail_oom();
        goto done;
    }
    if (!triangles)
        for (uint32_t f = 0; f < nf; f++)
            for (uint32_t c = m->face_offsets[f]; c < m->face_offsets[f + 1]; c++)
                corner_face[c] = f;
    s = geo_edge_buckets_build(m, &ring, rep, nv, &eb);
    if (s)
        goto done;

    for (uint32_t c = 0; c < ni; c++)
        cluster[c] = c;
    for (uint32_t u = 0; u < nv; u++) {
        uint32_t b = eb.offsets[u], e = eb.offsets[u + 1];
        while (b < e) {
            uint32_t run = b + 1;
            while (run < e && (eb.entries[run] >> 32) == (eb.entries[b] >> 32))
                run++;
            if (run - b == 2) {
                uint32_t c1 = (uint32_t)eb.entries[b], c2 = (uint32_t)eb.entries[b + 1];
                uint32_t f1 = triangles ? c1 / 3 : corner_face[c1];
                uint32_t f2 = triangles ? c2 / 3 : corner_face[c2];
                const float *n1 = frames[f1].n, *n2 = frames[f2].n;
                bool smooth = !vec_is_zero(n1) && !vec_is_zero(n2) &&
                              n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2] >= cos_crease;
                if (smooth) {
                    bool forward1 = rep[idx[c1]] == u, forward2 = rep[idx[c2]] == u;
                    if (forward1 != forward2) {
                        geo_uf_union(cluster, c1, ring_next(&ring, c2));
                        geo_uf_union(cluster, ring_next(&ring, c1), c2);
                    } else {
                        geo_uf_union(cluster, c1, c2);
                        geo_uf_union(cluster, ring_next(&ring, c1), ring_next(&ring, c2));
                    }
                }
            }
            b = run;
        }
    }
    geo_corner_ring_free(m, &ring);

    /* Number the clusters in place: roots are their sets' smallest corner, so
     * one ascending pass sees every root before its members. */
    for (uint32_t c = 0; c < ni; c++)
        cluster[c] = geo_uf_find(cluster, c);
    for (uint32_t c = 0; c < ni; c++)
        cluster[c] = cluster[c] == c ? clusters++ : cluster[cluster[c]];

    /* The edge buckets are done with; their memory, already paged in, holds
     * the per-vertex corner lists and the per-cluster sums when it is big
     * enough (it usually is: one cluster per vertex or so). */
    vertex_start = eb.offsets;
    block_bytes = (size_t)ni * 4 + (size_t)clusters * 20;
    if (block_bytes <= (size_t)eb.count * 8) {
        block = eb.entries;
    } else if (!(block = geo_alloc_array(a, block_bytes, 1))) {
        s = geo_fail_oom();
        goto done;
    }
    acc = block;
    stamp = (uint32_t *)(acc + (size_t)clusters * 3);
    assign = stamp + clusters;
    vertex_corners = assign + clusters;
    memset(acc, 0, (size_t)clusters * 12);
    for (uint32_t f = 0; f < nf; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t n = geo_mesh_face_size(m, f), base = m->face_offsets[f];
        for (uint32_t i = 0; i < n; i++) {
            float w = corner_weight(m, weight, &frames[f], c, n, i);
            float *d = acc + (size_t)cluster[base + i] * 3;
            d[0] += w * frames[f].n[0];
            d[1] += w * frames[f].n[1];
            d[2] += w * frames[f].n[2];
        }
    }

    /* Corners grouped by vertex (counting sort). */
    memset(vertex_start, 0, ((size_t)nv + 1) * 4);
    for (uint32_t c = 0; c < ni; c++)
        vertex_start[idx[c] + 1]++;
    for (uint32_t v = 0; v < nv; v++)
        vertex_start[v + 1] += vertex_start[v];
    for (uint32_t c = 0; c < ni; c++)
        vertex_corners[vertex_start[idx[c]]++] = c;
    memmove(vertex_start + 1, vertex_start, (size_t)nv * 4);
    vertex_start[0] = 0;

    /* Two passes over each vertex's clusters: count the copies needed, grow
     * the vertex arrays once, then assign. The first cluster met at a vertex
     * keeps the vertex's own index. */
    uint64_t extra = 0;
    for (int pass = 0; pass < 2; pass++) {
        memset(stamp, 0, (size_t)clusters * 4);
        uint32_t next_new = nv;
        for (uint32_t v = 0; v < nv; v++) {
            uint32_t b = vertex_start[v], e = vertex_start[v + 1];
            if (b == e)
                continue;
            uint32_t main_cluster = cluster[vertex_corners[b]];
            for (uint32_t i = b; i < e; i++)
                if (!vec_is_zero(acc + (size_t)cluster[vertex_corners[i]] * 3)) {
                    main_cluster = cluster[vertex_corners[i]];
                    break;
                }
            bool first = true;
            for (uint32_t i = b; i < e; i++) {
                uint32_t c = vertex_corners[i], k = cluster[c];
                if (vec_is_zero(acc + (size_t)k * 3))
                    k = main_cluster;
                if (stamp[k] != v + 1) {
                    stamp[k] = v + 1;
                    if (pass == 0) {
                        extra += !first;
                    } else {
                        uint32_t out = v;
                        if (!first) {
                            out = next_new++;
                            memcpy(m->positions + (size_t)out * 3, m->positions + (size_t)v * 3, 12);
                            if (m->uvs)
                                memcpy(m->uvs + (size_t)out * 2, m->uvs + (size_t)v * 2, 8);
                            if (m->colors)
                                memcpy(m->colors + (size_t)out * 4, m->colors + (size_t)v * 4, 16);
                            if (m->vertex_origin)
                                m->vertex_origin[out] = m->vertex_origin[v];
                        }
                        assign[k] = out;
                        store_unit(m->normals + (size_t)out * 3, acc + (size_t)k * 3);
                    }
                    first = false;
                }
                if (pass == 1)
                    idx[c] = assign[k];
            }
        }
        if (pass == 0) {
            if ((uint64_t)nv + extra > UINT32_MAX) {
                s = geo_fail(GEO_ERR_LIMIT, "normals: splitting creases needs %llu vertices, over the 32-bit limit",
                             (unsigned long long)(nv + extra));
                goto done;
            }
            s = geo_mesh_add_vertices(m, (uint32_t)extra, NULL);
            if (s)
                goto done;
            memset(m->normals, 0, (size_t)nv * 12); /* unreferenced vertices keep (0, 0, 0) */
        }
    }
done:
    if (block && block != (void *)eb.entries)
        geo_free_array(a, block, block_bytes, 1);
    geo_edge_buckets_free(m, &eb);
    geo_corner_ring_free(m, &ring);
    geo_free_array(a, cluster, ni, 4);
    geo_free_array(a, corner_face, ni, 4);
    return s;
}

geo_status geo_mesh_compute_normals(geo_mesh *m, const geo_normal_options *options)
{
    geo_normal_options o = options ? *options : geo_normal_options_default();
    if (o.weight != GEO_NORMAL_WEIGHT_AREA && o.weight != GEO_NORMAL_WEIGHT_ANGLE &&
        o.weight != GEO_NORMAL_WEIGHT_UNIFORM)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "normals: unknown weighting %d", (int)o.weight);
    if (!(o.crease_angle_degrees >= 0.0f && o.crease_angle_degrees <= 180.0f))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "normals: crease angle must be 0 to 180 degrees, got %g",
                        (double)o.crease_angle_degrees);
    geo_status s = geo_mesh_check(m);
    if (s)
        return s;
    const geo_allocator *a = m->allocator;
    const uint32_t nv = m->vertex_count, nf = m->face_count;
    s = geo_mesh_enable_attributes(m, GEO_ATTR_NORMAL);
    if (s)
        return s;
    const bool creased = o.crease_angle_degrees > 0.0f;
    face_frame *frames = creased ? geo_alloc_array(a, nf, sizeof(face_frame)) : NULL;
    uint32_t *rep = geo_alloc_array(a, nv, 4);
    if ((creased && !frames) || !rep)
        s = geo_fail_oom();
    if (!s)
        s = position_representatives(m, rep);
    if (!s && creased) {
        for (uint32_t f = 0; f < nf; f++)
            face_frame_of(m, f, &frames[f]);
        s = normals_creased(m, o.weight, frames, rep, o.crease_angle_degrees);
    } else if (!s) {
        s = normals_smooth(m, o.weight, rep);
    }
    geo_free_array(a, frames, nf, sizeof(face_frame));
    geo_free_array(a, rep, nv, 4);
    return s;
}
