/* geo_mesh welding (exact, or within an epsilon on a grid) and removal of
 * unreferenced vertices, both through one vertex compaction. */
#include <math.h>
#include <string.h>

#include "geo/mesh.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/hash_table.h"

/* ---- vertex compaction shared by weld and remove_unreferenced ----------- */

/* Moves every kept vertex to its new slot. Kept vertices are those whose
 * remap value equals the running count of kept vertices before them (new
 * indices are handed out in ascending order); the rest map onto an earlier
 * vertex or to UINT32_MAX. Moving only ever goes downwards, so it is in
 * place. */
static void compact_vertices(geo_mesh *m, const uint32_t *remap)
{
    uint32_t kept = 0;
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        if (remap[v] != kept)
            continue;
        if (kept != v) {
            memcpy(m->positions + (size_t)kept * 3, m->positions + (size_t)v * 3, 12);
            if (m->normals)
                memcpy(m->normals + (size_t)kept * 3, m->normals + (size_t)v * 3, 12);
            if (m->uvs)
                memcpy(m->uvs + (size_t)kept * 2, m->uvs + (size_t)v * 2, 8);
            if (m->colors)
                memcpy(m->colors + (size_t)kept * 4, m->colors + (size_t)v * 4, 16);
            if (m->vertex_origin)
                m->vertex_origin[kept] = m->vertex_origin[v];
        }
        kept++;
    }
    m->vertex_count = kept;
}

/* Rewrites lines and points through remap; consecutive repeats in a line are
 * merged and lines left with fewer than two vertices disappear. */
static void remap_lines_and_points(geo_mesh *m, const uint32_t *remap)
{
    uint32_t out_lines = 0, w = 0;
    for (uint32_t l = 0; l < m->line_count; l++) {
        uint32_t b = m->line_offsets[l], e = m->line_offsets[l + 1], start = w;
        for (uint32_t i = b; i < e; i++) {
            uint32_t v = remap[m->line_indices[i]];
            if (w == start || m->line_indices[w - 1] != v)
                m->line_indices[w++] = v;
        }
        if (w - start < 2) {
            w = start;
            continue;
        }
        m->line_offsets[out_lines] = start;
        m->line_offsets[++out_lines] = w;
    }
    m->line_count = out_lines;
    if (m->line_offsets && out_lines == 0)
        m->line_offsets[0] = 0;
    for (uint32_t p = 0; p < m->point_count; p++)
        m->point_indices[p] = remap[m->point_indices[p]];
}

/* Rewrites face corners through remap. Unless keep_degenerate, repeated
 * consecutive corners (cyclically) are merged, and faces left with fewer
 * than three corners are removed together with their material and
 * smoothing entries; group ranges shrink accordingly. Returns the number of
 * faces removed, or UINT32_MAX when scratch memory ran out. */
static uint32_t remap_faces(geo_mesh *m, const uint32_t *remap, bool keep_degenerate)
{
    const uint32_t nf = m->face_count;
    uint32_t *idx = m->indices;
    if (keep_degenerate) {
        for (uint32_t i = 0; i < m->face_offsets[nf]; i++)
            idx[i] = remap[idx[i]];
        return 0;
    }
    uint32_t *kept_before = m->group_count ? geo_alloc_array(m->allocator, (uint64_t)nf + 1, 4) : NULL;
    if (m->group_count && !kept_before)
        return UINT32_MAX;
    uint32_t out = 0, w = 0, b = 0;
    for (uint32_t f = 0; f < nf; f++) {
        uint32_t e = m->face_offsets[f + 1], start = w;
        if (kept_before)
            kept_before[f] = out;
        for (uint32_t i = b; i < e; i++) {
            uint32_t v = remap[idx[i]];
            if (w == start || idx[w - 1] != v)
                idx[w++] = v;
        }
        while (w - start > 1 && idx[w - 1] == idx[start])
            w--;
        b = e;
        if (w - start < 3) {
            w = start;
            continue;
        }
        if (m->face_materials)
            m->face_materials[out] = m->face_materials[f];
        if (m->face_smoothing)
            m->face_smoothing[out] = m->face_smoothing[f];
        m->face_offsets[++out] = w;
    }
    m->face_count = out;
    if (kept_before) {
        kept_before[nf] = out;
        for (uint32_t g = 0; g < m->group_count; g++) {
            geo_group *gr = &m->groups[g];
            uint32_t gb = gr->first_face < nf ? gr->first_face : nf;
            uint64_t end = (uint64_t)gr->first_face + gr->face_count;
            uint32_t ge = end < nf ? (uint32_t)end : nf;
            gr->first_face = kept_before[gb];
            gr->face_count = kept_before[ge] - kept_before[gb];
        }
        geo_free_array(m->allocator, kept_before, (uint64_t)nf + 1, 4);
    }
    return nf - out;
}

/* ---- weld -------------------------------------------------------------- */

geo_weld_options geo_weld_options_default(void)
{
    geo_weld_options o;
    memset(&o, 0, sizeof o);
    return o;
}

/* The words a vertex is compared on: position, then (unless positions_only)
 * normal, uv and colour, each float with -0 folded into +0. */
typedef struct weld_context {
    const geo_mesh *mesh;
    bool positions_only;
    /* epsilon mode: 1 / (2 epsilon) */
    double inverse_cell;
} weld_context;

static unsigned vertex_words(const weld_context *w, uint32_t v, uint32_t *out)
{
    const geo_mesh *m = w->mesh;
    unsigned n = 0;
    for (int k = 0; k < 3; k++)
        out[n++] = float_key(m->positions[(size_t)v * 3 + k]);
    if (w->positions_only)
        return n;
    if (m->normals)
        for (int k = 0; k < 3; k++)
            out[n++] = float_key(m->normals[(size_t)v * 3 + k]);
    if (m->uvs)
        for (int k = 0; k < 2; k++)
            out[n++] = float_key(m->uvs[(size_t)v * 2 + k]);
    if (m->colors)
        for (int k = 0; k < 4; k++)
            out[n++] = float_key(m->colors[(size_t)v * 4 + k]);
    return n;
}

static uint64_t vertex_rehash(const void *context, uint32_t v)
{
    uint32_t words[12];
    unsigned n = vertex_words(context, v, words);
    return hash_words(words, n);
}

/* Exact weld: a hash set of first occurrences. remap[v] receives the new
 * index and *unique the number of distinct vertices. */
static geo_status weld_exact(const weld_context *w, uint32_t *remap, uint32_t *unique)
{
    const geo_mesh *m = w->mesh;
    id_table table;
    geo_status s = geo_id_table_init(&table, m->allocator, m->vertex_count / 4, vertex_rehash, w);
    if (s)
        return s;
    uint32_t count = 0;
    const uint32_t nv = m->vertex_count;
    uint64_t ahead[LOOKAHEAD];
    for (uint32_t v = 0; v < LOOKAHEAD && v < nv; v++)
        ahead[v] = vertex_rehash(w, v);
    for (uint32_t v = 0; v < nv && !s; v++) {
        uint32_t words[12], other[12];
        unsigned n = vertex_words(w, v, words);
        uint64_t h = ahead[v % LOOKAHEAD];
        if (v + LOOKAHEAD < nv) {
            uint64_t later = vertex_rehash(w, v + LOOKAHEAD);
            ahead[v % LOOKAHEAD] = later;
            GEO_PREFETCH(&table.slots[(size_t)later & table.mask]);
        }
        size_t i = (size_t)h & table.mask;
        uint32_t found = UINT32_MAX;
        for (; table.slots[i] != ID_EMPTY; i = (i + 1) & table.mask) {
            uint64_t e = table.slots[i];
            if (!slot_tag_matches(e, h))
                continue;
            vertex_words(w, slot_id(e), other);
            if (memcmp(words, other, n * 4) == 0) {
                found = slot_id(e);
                break;
            }
        }
        if (found != UINT32_MAX) {
            remap[v] = remap[found];
        } else {
            remap[v] = count++;
            s = id_table_insert_at(&table, i, h, v);
        }
    }
    geo_id_table_free(&table);
    *unique = count;
    return s;
}

/* Epsilon weld on a uniform grid of cells 2*epsilon wide. Vertices are taken
 * in order; each one joins the nearest earlier representative within
 * epsilon in its own cell, else the nearest within epsilon in the
 * neighbouring cells, or becomes a representative itself. A point within
 * epsilon of p lies in p's cell or, per axis, in the neighbour on the side
 * of the cell p is nearer to, so at most 8 cells are searched. Representatives are pairwise more
 * than epsilon apart (when attributes agree), which bounds how many share a
 * cell and keeps the whole pass linear. Cells are a hash table keyed by the
 * integer cell coordinates, each holding a chain of its representatives. */
typedef struct grid_cell { int64_t c[3]; } grid_cell;

static inline int64_t grid_coordinate(double t)
{
    const double limit = 4611686018427387904.0; /* 2^62: room for +-1 */
    double f = floor(t);
    if (f > limit)
        f = limit;
    if (f < -limit)
        f = -limit;
    return (int64_t)f;
}

static inline grid_cell grid_cell_of(const weld_context *w, uint32_t v)
{
    grid_cell g;
    for (int k = 0; k < 3; k++)
        g.c[k] = grid_coordinate((double)w->mesh->positions[(size_t)v * 3 + k] * w->inverse_cell);
    return g;
}

static inline uint64_t grid_hash(grid_cell g)
{
    return hash_mix((uint64_t)g.c[0] * 0x9e3779b97f4a7c15ULL ^ (uint64_t)g.c[1] * 0xc2b2ae3d27d4eb4fULL ^
                    (uint64_t)g.c[2] * 0x165667b19e3779f9ULL);
}

static uint64_t grid_rehash(const void *context, uint32_t v)
{
    return grid_hash(grid_cell_of(context, v));
}

static bool attributes_within(const geo_mesh *m, uint32_t a, uint32_t b, float eps)
{
    if (m->normals)
        for (int k = 0; k < 3; k++)
            if (!(fabsf(m->normals[(size_t)a * 3 + k] - m->normals[(size_t)b * 3 + k]) <= eps))
                return false;
    if (m->uvs)
        for (int k = 0; k < 2; k++)
            if (!(fabsf(m->uvs[(size_t)a * 2 + k] - m->uvs[(size_t)b * 2 + k]) <= eps))
                return false;
    if (m->colors)
        for (int k = 0; k < 4; k++)
            if (!(fabsf(m->colors[(size_t)a * 4 + k] - m->colors[(size_t)b * 4 + k]) <= eps))
                return false;
    return true;
}

static geo_status weld_epsilon(const weld_context *w, float eps, uint32_t *remap, uint32_t *unique)
{
    const geo_mesh *m = w->mesh;
    const geo_allocator *a = m->allocator;
    uint32_t *chain = geo_alloc_array(a, m->vertex_count, 4); /* next representative in the cell */
    if (!chain)
        return geo_fail_oom();
    id_table table;
    geo_status s = geo_id_table_init(&table, a, m->vertex_count / 4, grid_rehash, w);
    if (s) {
        geo_free_array(a, chain, m->vertex_count, 4);
        return s;
    }
    const double eps2 = (double)eps * eps;
    uint32_t count = 0;
    for (uint32_t v = 0; v < m->vertex_count && !s; v++) {
        if (v + LOOKAHEAD < m->vertex_count)
            GEO_PREFETCH(&table.slots[(size_t)grid_rehash(w, v + LOOKAHEAD) & table.mask]);
        const float *p = m->positions + (size_t)v * 3;
        grid_cell home;
        int64_t side[3];
        for (int k = 0; k < 3; k++) {
            double t = (double)p[k] * w->inverse_cell;
            home.c[k] = grid_coordinate(t);
            side[k] = t - floor(t) < 0.5 ? -1 : 1;
        }
        uint32_t best = UINT32_MAX;
        double best_d2 = INFINITY;
        size_t home_slot = 0;
        for (int n = 0; n < 8; n++) {
            grid_cell g = home;
            for (int k = 0; k < 3; k++)
                if (n & (1 << k))
                    g.c[k] += side[k];
            uint64_t h = grid_hash(g);
            size_t i = (size_t)h & table.mask;
            for (; table.slots[i] != ID_EMPTY; i = (i + 1) & table.mask) {
                uint64_t e = table.slots[i];
                if (!slot_tag_matches(e, h))
                    continue;
                grid_cell o = grid_cell_of(w, slot_id(e));
                if (o.c[0] != g.c[0] || o.c[1] != g.c[1] || o.c[2] != g.c[2])
                    continue;
                for (uint32_t r = slot_id(e); r != UINT32_MAX; r = chain[r]) {
                    const float *q = m->positions + (size_t)r * 3;
                    double d2 = 0;
                    for (int k = 0; k < 3; k++)
                        d2 += ((double)p[k] - q[k]) * ((double)p[k] - q[k]);
                    if (d2 > eps2 || (d2 == best_d2 && r > best) || d2 > best_d2)
                        continue;
                    if (!w->positions_only && !attributes_within(m, v, r, eps))
                        continue;
                    best = r;
                    best_d2 = d2;
                }
                break;
            }
            if (n == 0) {
                home_slot = i;
                if (best != UINT32_MAX)
                    break; /* the usual case: a representative in its own cell */
            }
        }
        if (best != UINT32_MAX) {
            remap[v] = remap[best];
            continue;
        }
        remap[v] = count++;
        uint64_t e = table.slots[home_slot];
        if (e != ID_EMPTY) {
            /* Append after the cell's head so earlier representatives come first. */
            chain[v] = chain[slot_id(e)];
            chain[slot_id(e)] = v;
        } else {
            chain[v] = UINT32_MAX;
            s = id_table_insert_at(&table, home_slot, grid_hash(home), v);
        }
    }
    geo_id_table_free(&table);
    geo_free_array(a, chain, m->vertex_count, 4);
    *unique = count;
    return s;
}

geo_status geo_mesh_weld(geo_mesh *m, const geo_weld_options *options, uint32_t *remap,
                         geo_weld_stats *stats)
{
    geo_weld_options o = options ? *options : geo_weld_options_default();
    if (stats)
        memset(stats, 0, sizeof *stats);
    if (!(o.epsilon >= 0.0f) || !isfinite(o.epsilon))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "weld: epsilon must be finite and >= 0, got %g",
                        (double)o.epsilon);
    geo_status s = geo_mesh_check(m);
    if (s)
        return s;
    const uint32_t nv = m->vertex_count;
    uint32_t *map = remap ? remap : geo_alloc_array(m->allocator, nv, 4);
    if (!map)
        return geo_fail_oom();
    weld_context w = {m, o.positions_only, o.epsilon > 0 ? 0.5 / o.epsilon : 0};
    uint32_t unique = 0;
    /* An epsilon below the float spacing of the coordinates cannot merge
     * distinct positions, and its grid cells would overflow 64-bit
     * coordinates; then the exact weld gives the same answer. */
    bool exact = o.epsilon == 0.0f;
    if (!exact) {
        float largest = 0;
        for (size_t i = 0; i < (size_t)nv * 3; i++)
            largest = fmaxf(largest, fabsf(m->positions[i]));
        exact = (double)largest * w.inverse_cell >= 2305843009213693952.0; /* 2^61 */
    }
    if (exact)
        s = weld_exact(&w, map, &unique);
    else
        s = weld_epsilon(&w, o.epsilon, map, &unique);
    uint32_t dropped = 0;
    if (!s) {
        compact_vertices(m, map);
        dropped = remap_faces(m, map, o.keep_degenerate);
        if (dropped == UINT32_MAX) {
            /* Only the group bookkeeping failed to allocate; the faces are
             * still intact but unmapped, so map them without dropping. */
            remap_faces(m, map, true);
            dropped = 0;
            s = geo_fail_oom();
        }
        remap_lines_and_points(m, map);
    }
    if (!remap)
        geo_free_array(m->allocator, map, nv, 4);
    if (stats) {
        stats->vertices_before = nv;
        stats->vertices_after = m->vertex_count;
        stats->faces_dropped = dropped;
    }
    return s;
}

/* ---- remove unreferenced ----------------------------------------------- */

geo_status geo_mesh_remove_unreferenced(geo_mesh *m, uint32_t *remap)
{
    geo_status s = geo_mesh_check(m);
    if (s)
        return s;
    const uint32_t nv = m->vertex_count;
    uint32_t *map = remap ? remap : geo_alloc_array(m->allocator, nv, 4);
    if (!map)
        return geo_fail_oom();
    /* Mark with 0, then number the marked vertices in order; the rest keep
     * UINT32_MAX (which is also what `remap` reports for removed vertices). */
    memset(map, 0xff, (size_t)nv * 4);
    for (uint32_t i = 0; i < m->face_offsets[m->face_count]; i++)
        map[m->indices[i]] = 0;
    if (m->line_count)
        for (uint32_t i = 0; i < m->line_offsets[m->line_count]; i++)
            map[m->line_indices[i]] = 0;
    for (uint32_t p = 0; p < m->point_count; p++)
        map[m->point_indices[p]] = 0;
    uint32_t kept = 0;
    for (uint32_t v = 0; v < nv; v++)
        if (map[v] == 0)
            map[v] = kept++;
    compact_vertices(m, map);
    for (uint32_t i = 0; i < m->face_offsets[m->face_count]; i++)
        m->indices[i] = map[m->indices[i]];
    if (m->line_count)
        for (uint32_t i = 0; i < m->line_offsets[m->line_count]; i++)
            m->line_indices[i] = map[m->line_indices[i]];
    for (uint32_t p = 0; p < m->point_count; p++)
        m->point_indices[p] = map[m->point_indices[p]];
    if (!remap)
        geo_free_array(m->allocator, map, nv, 4);
    return GEO_OK;
}
