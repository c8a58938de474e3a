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

static const char *const weight_names[] = {[GEO_NORMAL_WEIGHT_AREA] = "area", [GEO_NORMAL_WEIGHT_ANGLE] = "angle",
                                           [GEO_NORMAL_WEIGHT_UNIFORM] = "uniform"};

const char *geo_normal_weight_name(geo_normal_weight weight)
{
    return geo_enum_name(weight_names, GEO_COUNT_OF(weight_names), (int)weight);
}

geo_status geo_normal_weight_from_name(const char *name, geo_normal_weight *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(weight_names, GEO_COUNT_OF(weight_names), "weight", name, &value);
    if (!s)
        *out = (geo_normal_weight)value;
    return s;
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

/* Face areas are kept times a power of two that brings the squared
 * bounding-box diagonal into [0.5, 1): the area weights of a mesh at 1e20
 * (areas near 1e40) or at 1e-25 would overflow or vanish in float. A power
 * of two scales every weighted sum exactly, so the normals keep their bits. */
static double area_scale(const geo_mesh *m)
{
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (size_t i = 0; i < (size_t)m->vertex_count * 3; i++) {
        double x = m->positions[i];
        lo[i % 3] = x < lo[i % 3] ? x : lo[i % 3];
        hi[i % 3] = x > hi[i % 3] ? x : hi[i % 3];
    }
    double diag2 = 0;
    for (int d = 0; d < 3 && m->vertex_count; d++)
        diag2 += (hi[d] - lo[d]) * (hi[d] - lo[d]);
    int e = 0;
    if (diag2 > 0)
        frexp(diag2, &e);
    return ldexp(1.0, -e);
}

static inline void face_frame_of(const geo_mesh *m, uint32_t f, double scale, face_frame *out)
{
    double n[3];
    face_vector_area(m->positions, geo_mesh_face(m, f), geo_mesh_face_size(m, f), n);
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; k++)
        out->n[k] = len > 0 ? (float)(n[k] / len) : 0.0f;
    out->area = (float)(0.5 * len * scale);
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

/* A sum of normals that nearly cancel (or is huge) is first brought near
 * length 1 by an exact power of two, so its squared length is neither a
 * float denormal (which would leave the result 1% off unit) nor infinite. */
static void store_unit(float *dst, const float *v)
{
    geo_vec3 a = geo_v3_load(v);
    double len2 = (double)a.x * a.x + (double)a.y * a.y + (double)a.z * a.z;
    if (len2 > 0 && (len2 < 0x1p-100 || len2 > 0x1p100)) {
        int e;
        frexp(sqrt(len2), &e);
        double k = ldexp(1.0, -e); /* up to 2^150: in double, not float */
        a = geo_v3((float)(a.x * k), (float)(a.y * k), (float)(a.z * k));
    }
    geo_v3_store(geo_v3_normalize(a), dst);
}

/* Smooth normals shared by all vertices at one position. */
static geo_status normals_smooth(geo_mesh *m, geo_normal_weight weight, const uint32_t *rep)
{
    const double scale = area_scale(m);
    float *acc = m->normals;
    memset(acc, 0, (size_t)m->vertex_count * 12);
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t n = geo_mesh_face_size(m, f);
        face_frame frame;
        face_frame_of(m, f, scale, &frame);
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

/* Joins the corners of each position across every edge shared by exactly
 * two faces whose normals are at most the crease apart: cluster[] is a
 * union-find over corners. */
static void join_smooth_corners(const geo_mesh *m, const corner_ring *ring, const edge_buckets *eb,
                                const uint32_t *rep, const uint32_t *corner_face, const face_frame *frames,
                                float cos_crease, uint32_t *cluster)
{
    const uint32_t nv = m->vertex_count, ni = m->face_offsets[m->face_count];
    const uint32_t *idx = m->indices;
    for (uint32_t c = 0; c < ni; c++)
        cluster[c] = c;
    for (uint32_t u = 0; u < nv; u++) {
        uint32_t b = eb->offsets[u], e = eb->offsets[u + 1];
        while (b < e) {
            uint32_t run = key_run_end(eb->entries, b, e);
            if (run - b == 2) {
                uint32_t c1 = (uint32_t)eb->entries[b], c2 = (uint32_t)eb->entries[b + 1];
                uint32_t f1 = corner_face ? corner_face[c1] : c1 / 3;
                uint32_t f2 = corner_face ? corner_face[c2] : c2 / 3;
                const float *n1 = frames[f1].n, *n2 = frames[f2].n;
                bool smooth = !vec_is_zero(n1) && !vec_is_zero(n2) &&
                              n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2] >= cos_crease;
                if (smooth) {
                    bool forward1 = rep[idx[c1]] == u, forward2 = rep[idx[c2]] == u;
                    if (forward1 != forward2) {
                        geo_uf_union(cluster, c1, ring_next(ring, c2));
                        geo_uf_union(cluster, ring_next(ring, c1), c2);
                    } else {
                        geo_uf_union(cluster, c1, c2);
                        geo_uf_union(cluster, ring_next(ring, c1), ring_next(ring, c2));
                    }
                }
            }
            b = run;
        }
    }
}

/* Numbers the clusters in place and returns their count: roots are their
 * sets' smallest corner, so one ascending pass sees every root before its
 * members. */
static uint32_t number_clusters(uint32_t *cluster, uint32_t ni)
{
    uint32_t clusters = 0;
    for (uint32_t c = 0; c < ni; c++)
        cluster[c] = geo_uf_find(cluster, c);
    for (uint32_t c = 0; c < ni; c++)
        cluster[c] = cluster[c] == c ? clusters++ : cluster[cluster[c]];
    return clusters;
}

/* Each cluster's weighted sum of its faces' normals into acc (3 per cluster, zeroed). */
static void sum_cluster_normals(const geo_mesh *m, geo_normal_weight weight, const face_frame *frames,
                                const uint32_t *cluster, uint32_t clusters, float *acc)
{
    memset(acc, 0, (size_t)clusters * 12);
    for (uint32_t f = 0; f < m->face_count; f++) {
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
}

/* Corners grouped by vertex (counting sort): vertex v's corners are
 * vertex_corners[vertex_start[v] .. vertex_start[v + 1]). */
static void group_corners_by_vertex(const geo_mesh *m, uint32_t *vertex_start, uint32_t *vertex_corners)
{
    const uint32_t nv = m->vertex_count, ni = m->face_offsets[m->face_count];
    const uint32_t *idx = m->indices;
    memset(vertex_start, 0, ((size_t)nv + 1) * 4);
    for (uint32_t c = 0; c < ni; c++)
        vertex_start[idx[c] + 1]++;
    for (uint32_t v = 0; v < nv; v++)
        vertex_start[v + 1] += vertex_start[v];
    for (uint32_t c = 0; c < ni; c++)
        vertex_corners[vertex_start[idx[c]]++] = c;
    memmove(vertex_start + 1, vertex_start, (size_t)nv * 4);
    vertex_start[0] = 0;
}

/* What splitting vertices by cluster works from: the first nv vertices
 * are the mesh's own, copies go after them. */
typedef struct cluster_split {
    uint32_t nv, clusters;
    const uint32_t *cluster, *vertex_start, *vertex_corners;
    const float *acc;
    uint32_t *stamp, *assign;
} cluster_split;

/* One pass over each vertex's clusters. The first cluster met at a vertex
 * keeps the vertex's own index; a cluster with no normal (degenerate
 * faces) joins the vertex's first real one. Counting (assign false)
 * returns how many copies are needed; assigning writes the copies, the
 * clusters' unit normals and the corners' new indices. */
static uint64_t split_by_cluster(geo_mesh *m, const cluster_split *sp, bool assign_pass)
{
    const uint32_t nv = sp->nv, *cluster = sp->cluster, *vertex_start = sp->vertex_start;
    const uint32_t *vertex_corners = sp->vertex_corners;
    const float *acc = sp->acc;
    uint32_t *stamp = sp->stamp, *assign = sp->assign, *idx = m->indices;
    uint64_t extra = 0;
    memset(stamp, 0, (size_t)sp->clusters * 4);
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
                if (!assign_pass) {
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
            if (assign_pass)
                idx[c] = assign[k];
        }
    }
    return extra;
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
    const bool triangles = ni == (uint64_t)nf * 3;
    const float cos_crease = cosf(crease_degrees * (float)(3.14159265358979323846 / 180.0));
    geo_status s = GEO_OK;
    corner_ring ring = {NULL, ni};
    s = geo_corner_ring_build(m, &ring);
    if (s)
        return s;
    uint32_t *cluster = geo_alloc_array(a, ni, 4);
    uint32_t *corner_face = triangles ? NULL : geo_alloc_array(a, ni, 4);
    void *block = NULL; /* acc, stamp, assign, vertex_corners */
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
    /* edges between positions, found by bucketing half-edges */
    s = geo_edge_buckets_build(m, &ring, rep, nv, &eb);
    if (s)
        goto done;
    /* corners joined across smooth edges, then the clusters numbered */
    join_smooth_corners(m, &ring, &eb, rep, corner_face, frames, cos_crease, cluster);
    geo_corner_ring_free(m, &ring);
    uint32_t clusters = number_clusters(cluster, ni);

    /* The edge buckets are done with; their memory, already paged in, holds
     * the per-vertex corner lists and the per-cluster sums when it is big
     * enough (it usually is: one cluster per vertex or so). */
    block_bytes = (size_t)ni * 4 + (size_t)clusters * 20;
    if (block_bytes <= (size_t)eb.count * 8) {
        block = eb.entries;
    } else if (!(block = geo_alloc_array(a, block_bytes, 1))) {
        s = geo_fail_oom();
        goto done;
    }
    cluster_split sp = {nv, clusters, cluster, eb.offsets, NULL, block, NULL, NULL};
    sp.stamp = (uint32_t *)((float *)block + (size_t)clusters * 3);
    sp.assign = sp.stamp + clusters;
    uint32_t *vertex_corners = sp.assign + clusters;
    sp.vertex_corners = vertex_corners;
    /* each cluster's normal sum */
    sum_cluster_normals(m, weight, frames, cluster, clusters, (float *)block);
    /* corners grouped by vertex */
    group_corners_by_vertex(m, eb.offsets, vertex_corners);
    /* the copies the creases need, and room for them */
    uint64_t extra = split_by_cluster(m, &sp, false);
    if ((uint64_t)nv + extra > UINT32_MAX) {
        s = geo_fail(GEO_ERR_LIMIT, "normals: splitting creases needs %llu vertices, over the 32-bit limit",
                     (unsigned long long)(nv + extra));
        goto done;
    }
    s = geo_mesh_add_vertices(m, (uint32_t)extra, NULL);
    if (s)
        goto done;
    memset(m->normals, 0, (size_t)nv * 12); /* unreferenced vertices keep (0, 0, 0) */
    /* one vertex per cluster, with the cluster's normal */
    split_by_cluster(m, &sp, true);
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
        const double scale = area_scale(m);
        for (uint32_t f = 0; f < nf; f++)
            face_frame_of(m, f, scale, &frames[f]);
        s = normals_creased(m, o.weight, frames, rep, o.crease_angle_degrees);
    } else if (!s) {
        s = normals_smooth(m, o.weight, rep);
    }
    geo_free_array(a, frames, nf, sizeof(face_frame));
    geo_free_array(a, rep, nv, 4);
    return s;
}
