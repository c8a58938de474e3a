/* The public entry points of the simplifier (geo/lod.h), each a list of
 * named steps: resolve the options, set up the state, collapse to each
 * target, write the result. */
#include <string.h>

#include "internal/error.h"
#include "lod/lod_options.h"
#include "lod/lod_state.h"

/* A ratio that never binds, for a run whose other criteria decide (the levels need a ratio > 0). */
#define LOD_RATIO_UNBOUND 1e-300

/* snapshot adds triangles in runs of this many (one call each, on the stack). */
enum { SNAPSHOT_RUN = 1024 };

static geo_status add_run(geo_mesh *r, const uint32_t *tri, const uint32_t *material, uint32_t count)
{
    uint32_t first = r->face_count;
    geo_status st = geo_mesh_add_faces(r, tri, count, 3);
    for (uint32_t i = 0; i < count && !st && r->face_materials; i++)
        r->face_materials[first + i] = material[i];
    return st;
}

/* The current state as a compact mesh: live triangles in their original
 * order (so groups stay contiguous), referenced vertices in theirs. */
static geo_status snapshot(const lod *s, geo_mesh **out)
{
    const geo_mesh *m = s->src;
    geo_mesh *r;
    geo_status st = geo_mesh_create(m->allocator, &r);
    if (st)
        return st;
    size_t remap_bytes = ((size_t)s->nv + 1) * sizeof(uint32_t);
    uint32_t *remap = geo_alloc(s->allocator, remap_bytes);
    if (!remap) {
        geo_mesh_destroy(r);
        return geo_fail_oom();
    }
    for (uint32_t v = 0; v < s->nv; v++)
        remap[v] = NONE;
    uint32_t nv = 0;
    for (uint32_t t = 0; t < s->nt; t++)
        if (!tri_dead(s, t))
            for (int k = 0; k < 3; k++)
                if (remap[s->tri[t * 3 + k]] == NONE)
                    remap[s->tri[t * 3 + k]] = 0;
    for (uint32_t v = 0; v < s->nv; v++)
        if (remap[v] != NONE)
            remap[v] = nv++;
    unsigned attrs = (s->normals ? GEO_ATTR_NORMAL : 0u) | (s->uvs ? GEO_ATTR_UV : 0u) | (s->colors ? GEO_ATTR_COLOR : 0u);
    st = geo_mesh_enable_attributes(r, attrs);
    if (!st)
        st = geo_mesh_reserve(r, nv, (uint32_t)s->live_tris, (uint32_t)s->live_tris * 3);
    if (!st)
        st = geo_mesh_add_vertices(r, nv, NULL);
    if (!st && m->vertex_origin) {
        r->vertex_origin = geo_alloc(r->allocator, (size_t)r->vertex_capacity * sizeof *r->vertex_origin);
        if (!r->vertex_origin)
            st = geo_fail_oom();
    }
    for (uint32_t v = 0; v < s->nv && !st; v++) {
        uint32_t n = remap[v];
        if (n == NONE)
            continue;
        memcpy(r->positions + (size_t)n * 3, s->pos + (size_t)v * 3, 12);
        if (s->normals)
            memcpy(r->normals + (size_t)n * 3, s->normals + (size_t)v * 3, 12);
        if (s->uvs)
            memcpy(r->uvs + (size_t)n * 2, s->uvs + (size_t)v * 2, 8);
        if (s->colors)
            memcpy(r->colors + (size_t)n * 4, s->colors + (size_t)v * 4, 16);
        if (r->vertex_origin)
            r->vertex_origin[n] = m->vertex_origin[v];
    }
    for (uint32_t i = 0; i < m->material_count && !st; i++)
        st = geo_mesh_add_material(r, &m->materials[i], NULL);
    if (!st && m->face_materials) {
        r->face_materials = geo_alloc(r->allocator, (size_t)r->face_capacity * sizeof *r->face_materials);
        if (!r->face_materials)
            st = geo_fail_oom();
    }
    /* The triangles in runs (ending at group starts), each added at once. */
    uint32_t run[SNAPSHOT_RUN * 3], run_material[SNAPSHOT_RUN], run_count = 0, group = 0;
    for (uint32_t t = 0; t < s->nt && !st; t++) {
        if (tri_dead(s, t))
            continue;
        uint32_t f = s->tri_face ? s->tri_face[t] : 0;
        bool opens = group < m->group_count && m->groups[group].first_face <= f;
        if (opens || run_count == SNAPSHOT_RUN) {
            st = add_run(r, run, run_material, run_count);
            run_count = 0;
        }
        /* Open the groups whose range starts at or before this face. */
        while (!st && group < m->group_count && m->groups[group].first_face <= f)
            st = geo_mesh_begin_group(r, m->groups[group++].name);
        for (int k = 0; k < 3; k++)
            run[run_count * 3 + k] = remap[s->tri[t * 3 + k]];
        run_material[run_count++] = m->face_materials ? m->face_materials[f] : 0;
    }
    if (!st)
        st = add_run(r, run, run_material, run_count);
    if (!st && m->material_library) {
        size_t n = strlen(m->material_library) + 1;
        r->material_library = geo_alloc(r->allocator, n);
        if (r->material_library)
            memcpy(r->material_library, m->material_library, n);
    }
    geo_free(s->allocator, remap, remap_bytes);
    if (st) {
        geo_mesh_destroy(r);
        return st;
    }
    *out = r;
    return GEO_OK;
}

static uint64_t target_of(const lod *s, double ratio)
{
    return geo_lod_target_count(s->opt.target_triangles, ratio, s->nt);
}

static void finish_stats(const lod *s, const geo_mesh *r, geo_lod_stats *stats, double t0)
{
    if (!stats)
        return;
    stats->triangles_out = r->face_count;
    stats->vertices_out = r->vertex_count;
    stats->error_relative = s->diag > 0 ? stats->error / s->diag : 0;
    stats->seconds = geo_wall_seconds() - t0;
}

static geo_status check_level_ratios(const double *ratios, uint32_t count, geo_mesh **out)
{
    for (uint32_t i = 0; i < count; i++) {
        out[i] = NULL;
        if (!(ratios[i] > 0 && ratios[i] <= 1) || (i > 0 && ratios[i] > ratios[i - 1]))
            return geo_fail(GEO_ERR_INVALID_ARGUMENT,
                            "simplify: level ratios must lie in (0, 1] and decrease (got %g)", ratios[i]);
    }
    return GEO_OK;
}

static void destroy_levels(geo_mesh **out, uint32_t count)
{
    for (uint32_t i = 0; i < count; i++) {
        geo_mesh_destroy(out[i]);
        out[i] = NULL;
    }
}

geo_status geo_lod_simplify_levels(const geo_mesh *mesh, const geo_lod_options *options, const double *ratios,
                                   uint32_t count, geo_mesh **out, geo_lod_stats *stats)
{
    double t0 = geo_wall_seconds();
    geo_status st = check_level_ratios(ratios, count, out);
    if (st)
        return st;
    lod s;
    geo_lod_stats running;
    st = geo_lod_init(&s, mesh, options, &running);
    double max_error = s.opt.max_error * s.diag;
    bool exhausted = false;
    for (uint32_t i = 0; i < count && !st; i++) {
        uint64_t target = target_of(&s, ratios[i]);
        if (!exhausted)
            st = geo_lod_run_until(&s, target, max_error, &exhausted);
        if (!st)
            st = snapshot(&s, &out[i]);
        if (!st && stats) {
            stats[i] = running;
            stats[i].triangles_target = target;
            finish_stats(&s, out[i], &stats[i], t0);
        }
    }
    geo_lod_free(&s);
    if (st)
        destroy_levels(out, count);
    return st;
}

/* Swaps the contents so the caller's pointer holds the result, and frees the other. */
static void replace_mesh(geo_mesh *mesh, geo_mesh *r)
{
    geo_mesh tmp = *mesh;
    *mesh = *r;
    *r = tmp;
    geo_mesh_destroy(r);
}

geo_status geo_lod_simplify(geo_mesh *mesh, const geo_lod_options *options, geo_lod_stats *stats)
{
    geo_lod_options o;
    geo_status st = geo_lod_options_resolve(options, 0, true, &o, NULL);
    if (st)
        return st;
    /* Set-up weighs the planes by the target, so the ratio goes in the options too. */
    if (o.target_ratio == 0)
        o.target_ratio = LOD_RATIO_UNBOUND;
    double ratio = o.target_ratio;
    geo_mesh *r;
    st = geo_lod_simplify_levels(mesh, &o, &ratio, 1, &r, stats);
    if (st)
        return st;
    replace_mesh(mesh, r);
    return GEO_OK;
}
