/* Progressive meshes (Hoppe 1996) in vertex-collapse form, built from a
 * halfedge-collapse run's records (book §13.8, Figure 145), and their levels
 * extracted. A progressive mesh comes from its mesh's allocator, with
 * collapse_to sized for the mesh's vertices and face_level for its faces
 * (plus one each), which is what geo_progressive_destroy frees. */
#include <string.h>

#include "internal/error.h"
#include "lod/lod_options.h"
#include "lod/lod_state.h"

/* The arrays of a progressive mesh in the making, freed by pm_parts_free. */
typedef struct pm_parts {
    const geo_allocator *allocator;
    uint32_t nv, nt;
    uint32_t *order;       /* nv + 1: vertex ids in level order */
    uint32_t *rank;        /* nv + 1: each vertex's place in that order */
    uint32_t *level;       /* nt + 1: per set-up triangle, the level it vanishes at */
    uint32_t *tri_order;   /* nt + 1: set-up triangles by level */
    uint32_t *collapse_to; /* nv + 1: handed to the progressive mesh */
    uint32_t *face_level;  /* nt + 1: handed to the progressive mesh */
    uint32_t base_vertices;
} pm_parts;

size_t geo_lod_pm_array_bytes(uint32_t n)
{
    return ((size_t)n + 1) * sizeof(uint32_t);
}

static void pm_parts_free(pm_parts *p)
{
    geo_free(p->allocator, p->order, geo_lod_pm_array_bytes(p->nv));
    geo_free(p->allocator, p->rank, geo_lod_pm_array_bytes(p->nv));
    geo_free(p->allocator, p->level, geo_lod_pm_array_bytes(p->nt));
    geo_free(p->allocator, p->tri_order, geo_lod_pm_array_bytes(p->nt));
    geo_free(p->allocator, p->collapse_to, geo_lod_pm_array_bytes(p->nv));
    geo_free(p->allocator, p->face_level, geo_lod_pm_array_bytes(p->nt));
}

static geo_status pm_parts_alloc(pm_parts *p, const lod *s)
{
    memset(p, 0, sizeof *p);
    p->allocator = s->allocator;
    p->nv = s->nv;
    p->nt = s->nt;
    p->order = geo_alloc(p->allocator, geo_lod_pm_array_bytes(p->nv));
    p->rank = geo_alloc(p->allocator, geo_lod_pm_array_bytes(p->nv));
    p->level = geo_alloc(p->allocator, geo_lod_pm_array_bytes(p->nt));
    p->tri_order = geo_alloc(p->allocator, geo_lod_pm_array_bytes(p->nt));
    p->collapse_to = geo_alloc(p->allocator, geo_lod_pm_array_bytes(p->nv));
    p->face_level = geo_alloc(p->allocator, geo_lod_pm_array_bytes(p->nt));
    if (!p->order || !p->rank || !p->level || !p->tri_order || !p->collapse_to || !p->face_level)
        return geo_fail_oom();
    return GEO_OK;
}

/* Vertex order: survivors first (in index order), then removed vertices,
 * last removed first, so every collapse target precedes its source. */
static void order_vertices(pm_parts *p, const lod *s)
{
    uint32_t n = 0;
    for (uint32_t v = 0; v < p->nv; v++)
        if (!s->dead[v])
            p->order[n++] = v;
    p->base_vertices = n;
    for (uint32_t r = s->record_count; r-- > 0;)
        p->order[n++] = s->records[r].removed;
    for (uint32_t i = 0; i < p->nv; i++)
        p->rank[p->order[i]] = i;
    for (uint32_t i = 0; i < p->nv; i++)
        p->collapse_to[i] = i;
    for (uint32_t r = 0; r < s->record_count; r++)
        p->collapse_to[p->rank[s->records[r].removed]] = p->rank[s->records[r].kept];
}

/* A triangle vanishes with the first of its vertices whose collapse lands
 * on another of its vertices; replaying the collapses finds it. Replay on
 * the source triangles: level = rank of the removed vertex. */
static void face_levels(pm_parts *p, const geo_mesh *m)
{
    uint32_t t = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        for (uint32_t i = 1; i + 1 < geo_mesh_face_size(m, f); i++) {
            uint32_t x[3] = {c[0], c[i], c[i + 1]};
            if (x[0] == x[1] || x[1] == x[2] || x[0] == x[2])
                continue;
            uint32_t r3[3] = {p->rank[x[0]], p->rank[x[1]], p->rank[x[2]]};
            /* Walk the levels down: at each step the highest-ranked
             * vertex is the next to collapse. */
            for (;;) {
                int hi = r3[0] > r3[1] ? (r3[0] > r3[2] ? 0 : 2) : (r3[1] > r3[2] ? 1 : 2);
                if (r3[hi] < p->base_vertices) {
                    p->level[t] = 0;
                    break;
                }
                uint32_t to = p->collapse_to[r3[hi]];
                if (to == r3[(hi + 1) % 3] || to == r3[(hi + 2) % 3]) {
                    p->level[t] = r3[hi];
                    break;
                }
                r3[hi] = to;
            }
            p->tri_order[t] = t;
            t++;
        }
    }
}

/* Triangles by level, ascending (counting sort over vertex ranks). */
static geo_status sort_faces_by_level(pm_parts *p)
{
    size_t count_bytes = ((size_t)p->nv + 2) * sizeof(uint32_t);
    uint32_t *count = geo_alloc(p->allocator, count_bytes);
    if (!count)
        return geo_fail_oom();
    memset(count, 0, count_bytes);
    for (uint32_t t = 0; t < p->nt; t++)
        count[p->level[t] + 1]++;
    for (uint32_t i = 0; i <= p->nv; i++)
        count[i + 1] += count[i];
    for (uint32_t t = 0; t < p->nt; t++)
        p->tri_order[count[p->level[t]]++] = t;
    geo_free(p->allocator, count, count_bytes);
    return GEO_OK;
}

/* The mesh of every vertex (in level order, with its attributes) and every
 * source triangle (ranked indices, by level); fills face_level alongside. */
static geo_status build_mesh(pm_parts *p, const geo_mesh *mesh, geo_mesh **out)
{
    geo_mesh *r;
    geo_status st = geo_mesh_create(mesh->allocator, &r);
    if (st)
        return st;
    st = geo_mesh_enable_attributes(r, geo_mesh_attributes(mesh));
    if (!st)
        st = geo_mesh_reserve(r, p->nv, p->nt, p->nt * 3);
    if (!st)
        st = geo_mesh_add_vertices(r, p->nv, NULL);
    for (uint32_t i = 0; i < p->nv && !st; i++) {
        uint32_t v = p->order[i];
        memcpy(r->positions + (size_t)i * 3, mesh->positions + (size_t)v * 3, 12);
        if (mesh->normals)
            memcpy(r->normals + (size_t)i * 3, mesh->normals + (size_t)v * 3, 12);
        if (mesh->uvs)
            memcpy(r->uvs + (size_t)i * 2, mesh->uvs + (size_t)v * 2, 8);
        if (mesh->colors)
            memcpy(r->colors + (size_t)i * 4, mesh->colors + (size_t)v * 4, 16);
    }
    size_t src_bytes = ((size_t)p->nt * 3 + 1) * sizeof(uint32_t);
    uint32_t *src_tri = st ? NULL : geo_alloc(p->allocator, src_bytes);
    if (!st && !src_tri)
        st = geo_fail_oom();
    if (!st) {
        /* The source triangles (in set-up order, ranked indices), reordered by level. */
        uint32_t t = 0;
        for (uint32_t f = 0; f < mesh->face_count; f++) {
            const uint32_t *c = geo_mesh_face(mesh, f);
            for (uint32_t i = 1; i + 1 < geo_mesh_face_size(mesh, f); i++) {
                if (c[0] == c[i] || c[i] == c[i + 1] || c[0] == c[i + 1])
                    continue;
                src_tri[t * 3] = p->rank[c[0]], src_tri[t * 3 + 1] = p->rank[c[i]],
                src_tri[t * 3 + 2] = p->rank[c[i + 1]];
                t++;
            }
        }
        for (uint32_t i = 0; i < p->nt && !st; i++) {
            uint32_t tt = p->tri_order[i];
            st = geo_mesh_add_face(r, src_tri + (size_t)tt * 3, 3);
            p->face_level[i] = p->level[tt];
        }
    }
    geo_free(p->allocator, src_tri, src_bytes);
    if (st) {
        geo_mesh_destroy(r);
        return st;
    }
    *out = r;
    return GEO_OK;
}

geo_status geo_lod_pm_assemble(geo_mesh *mesh, uint32_t *collapse_to, uint32_t *face_level, uint32_t base_vertices,
                               geo_progressive_mesh **out)
{
    geo_progressive_mesh *pm = geo_alloc(mesh->allocator, sizeof *pm);
    if (!pm) {
        geo_free(mesh->allocator, collapse_to, geo_lod_pm_array_bytes(mesh->vertex_count));
        geo_free(mesh->allocator, face_level, geo_lod_pm_array_bytes(mesh->face_count));
        geo_mesh_destroy(mesh);
        return geo_fail_oom();
    }
    pm->mesh = mesh;
    pm->collapse_to = collapse_to;
    pm->face_level = face_level;
    pm->base_vertices = base_vertices;
    *out = pm;
    return GEO_OK;
}

geo_status geo_lod_progressive(const geo_mesh *mesh, const geo_lod_options *options, geo_progressive_mesh **out,
                               geo_lod_stats *stats)
{
    double t0 = geo_wall_seconds();
    *out = NULL;
    geo_lod_options o = options ? *options : geo_lod_options_default();
    o.mode = GEO_LOD_HALFEDGE; /* vertices must keep their data across levels */
    lod s;
    geo_lod_stats running;
    geo_status st = geo_lod_init(&s, mesh, &o, &running);
    if (!st) {
        s.records = geo_alloc(s.allocator, ((size_t)s.nv + 1) * sizeof *s.records);
        if (!s.records)
            st = geo_fail_oom();
    }
    /* No criterion: every collapse allowed (the levels choose later). */
    uint64_t target = o.target_ratio > 0 || o.target_triangles
                          ? geo_lod_target_count(s.opt.target_triangles, o.target_ratio, s.nt)
                          : 0;
    bool exhausted;
    if (!st)
        st = geo_lod_run_until(&s, target, s.opt.max_error * s.diag, &exhausted);
    if (st) {
        geo_lod_free(&s);
        return st;
    }
    pm_parts p;
    geo_mesh *pm_mesh = NULL;
    st = pm_parts_alloc(&p, &s);
    if (!st) {
        order_vertices(&p, &s);
        face_levels(&p, mesh);
        st = sort_faces_by_level(&p);
    }
    if (!st)
        st = build_mesh(&p, mesh, &pm_mesh);
    if (!st) {
        /* The arrays go over to the progressive mesh (or are freed with the mesh). */
        st = geo_lod_pm_assemble(pm_mesh, p.collapse_to, p.face_level, p.base_vertices, out);
        p.collapse_to = p.face_level = NULL;
    }
    if (!st && stats) {
        *stats = running;
        stats->triangles_out = geo_progressive_triangle_count(*out, (*out)->base_vertices);
        stats->vertices_out = (*out)->base_vertices;
        stats->error_relative = s.diag > 0 ? stats->error / s.diag : 0;
        stats->seconds = geo_wall_seconds() - t0;
    }
    pm_parts_free(&p);
    geo_lod_free(&s);
    return st;
}

static bool same_position(const geo_mesh *m, uint32_t a, uint32_t b)
{
    const float *p = m->positions + (size_t)a * 3, *q = m->positions + (size_t)b * 3;
    return p[0] == q[0] && p[1] == q[1] && p[2] == q[2];
}

/* A seam collapses in twin pairs, recorded one after the other, so the two
 * removed vertices sit side by side in level order, at one position, going
 * to targets at one position: a level between them would open the seam, and
 * is taken one vertex finer. */
static uint32_t seam_pair_level(const geo_progressive_mesh *pm, uint32_t n)
{
    const geo_mesh *m = pm->mesh;
    if (n <= pm->base_vertices || n >= m->vertex_count)
        return n;
    uint32_t x = n - 1, y = n; /* y goes first when coarsening: it was removed before x */
    if (same_position(m, x, y) && same_position(m, pm->collapse_to[x], pm->collapse_to[y]))
        return n + 1;
    return n;
}

uint32_t geo_progressive_triangle_count(const geo_progressive_mesh *pm, uint32_t vertex_count)
{
    /* face_level is ascending: count the levels below vertex_count. */
    vertex_count = seam_pair_level(pm, vertex_count);
    uint32_t lo = 0, hi = pm->mesh->face_count;
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (pm->face_level[mid] < vertex_count)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

geo_status geo_progressive_extract(const geo_progressive_mesh *pm, uint32_t vertex_count, geo_mesh **out)
{
    const geo_mesh *m = pm->mesh;
    if (vertex_count < pm->base_vertices || vertex_count > m->vertex_count)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "progressive mesh: level %u outside [%u, %u]", vertex_count,
                        pm->base_vertices, m->vertex_count);
    vertex_count = seam_pair_level(pm, vertex_count);
    geo_mesh *r;
    geo_status st = geo_mesh_create(m->allocator, &r);
    if (!st)
        st = geo_mesh_enable_attributes(r, geo_mesh_attributes(m));
    if (!st)
        st = geo_mesh_add_vertices(r, vertex_count, NULL);
    if (st) {
        geo_mesh_destroy(r);
        return st;
    }
    memcpy(r->positions, m->positions, (size_t)vertex_count * 12);
    if (m->normals)
        memcpy(r->normals, m->normals, (size_t)vertex_count * 12);
    if (m->uvs)
        memcpy(r->uvs, m->uvs, (size_t)vertex_count * 8);
    if (m->colors)
        memcpy(r->colors, m->colors, (size_t)vertex_count * 16);
    uint32_t nt = geo_progressive_triangle_count(pm, vertex_count);
    for (uint32_t t = 0; t < nt && !st; t++) {
        uint32_t tri[3];
        for (int k = 0; k < 3; k++) {
            uint32_t v = m->indices[t * 3 + k];
            while (v >= vertex_count)
                v = pm->collapse_to[v];
            tri[k] = v;
        }
        st = geo_mesh_add_face(r, tri, 3);
    }
    if (st) {
        geo_mesh_destroy(r);
        return st;
    }
    *out = r;
    return GEO_OK;
}

void geo_progressive_destroy(geo_progressive_mesh *pm)
{
    if (!pm)
        return;
    const geo_allocator *a = pm->mesh->allocator;
    geo_free(a, pm->collapse_to, geo_lod_pm_array_bytes(pm->mesh->vertex_count));
    geo_free(a, pm->face_level, geo_lod_pm_array_bytes(pm->mesh->face_count));
    geo_mesh_destroy(pm->mesh);
    geo_free(a, pm, sizeof *pm);
}
