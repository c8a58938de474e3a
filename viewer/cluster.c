#include "cluster.h"

#include <geo/core.h>


#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { CELL_BITS = 21, MAX_PASSES = 8 };

typedef struct cell_table {
    uint64_t *keys; /* cell coordinates + 1 (0: empty slot) */
    uint32_t *ids;
    size_t mask;
} cell_table;

static uint64_t mix64(uint64_t x)
{
    x ^= x >> 33;
    x *= 0xff51afd7ed558ccdull;
    x ^= x >> 33;
    x *= 0xc4ceb9fe1a85ec53ull;
    x ^= x >> 33;
    return x;
}

static uint64_t cell_coordinate(float p, float lo, double inverse)
{
    double c = ((double)p - (double)lo) * inverse;
    const double top = (double)((1u << CELL_BITS) - 1);
    if (!(c > 0.0)) /* NaN too */
        return 0;
    return (uint64_t)(c < top ? c : top);
}

/* Cell of every vertex as a dense cluster id (first-seen order, so the same
 * mesh gives the same preview); the number of cells, or UINT32_MAX when they
 * would fill more than half the table (the grid is far too fine). */
static uint32_t assign_cells(const geo_mesh *mesh, const float lo[3], double cell, cell_table *t, uint32_t *cluster)
{
    memset(t->keys, 0, (t->mask + 1) * sizeof *t->keys);
    const double inverse = 1.0 / cell;
    uint32_t cells = 0;
    for (uint32_t v = 0; v < mesh->vertex_count; v++) {
        const float *p = mesh->positions + 3 * (size_t)v;
        uint64_t key = (cell_coordinate(p[0], lo[0], inverse) << (2 * CELL_BITS)) |
                       (cell_coordinate(p[1], lo[1], inverse) << CELL_BITS) | cell_coordinate(p[2], lo[2], inverse);
        key += 1;
        size_t slot = (size_t)mix64(key) & t->mask;
        while (t->keys[slot] && t->keys[slot] != key)
            slot = (slot + 1) & t->mask;
        if (!t->keys[slot]) {
            if (cells >= t->mask / 2)
                return UINT32_MAX;
            t->keys[slot] = key;
            t->ids[slot] = cells++;
        }
        cluster[v] = t->ids[slot];
    }
    return cells;
}

/* Triangles the clustering keeps (a fan per face, corners in distinct cells). */
static uint64_t count_kept(const geo_mesh *mesh, const uint32_t *cluster, uint32_t *out)
{
    uint64_t kept = 0;
    for (uint32_t f = 0; f < mesh->face_count; f++) {
        const uint32_t *c = mesh->indices + mesh->face_offsets[f];
        const uint32_t n = mesh->face_offsets[f + 1] - mesh->face_offsets[f];
        for (uint32_t i = 1; i + 1 < n; i++) {
            uint32_t a = cluster[c[0]], b = cluster[c[i]], d = cluster[c[i + 1]];
            if (a == b || b == d || a == d)
                continue;
            if (out) {
                out[3 * kept] = a;
                out[3 * kept + 1] = b;
                out[3 * kept + 2] = d;
            }
            kept++;
        }
    }
    return kept;
}

geo_status geo_view_cluster(const geo_mesh *mesh, uint64_t target_triangles, geo_mesh **out)
{
    *out = NULL;
    if (!mesh || mesh->vertex_count == 0 || mesh->face_count == 0 || target_triangles < 1)
        return geo_fail(GEO_ERR_INVALID_DATA, "cluster: no faces to reduce");
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t v = 0; v < mesh->vertex_count; v++)
        for (int k = 0; k < 3; k++) {
            float x = mesh->positions[3 * (size_t)v + k];
            lo[k] = x < lo[k] ? x : lo[k];
            hi[k] = x > hi[k] ? x : hi[k];
        }
    double area = geo_mesh_area(mesh);
    double extent = 0.0;
    for (int k = 0; k < 3; k++)
        extent = fmax(extent, (double)hi[k] - lo[k]);
    if (!isfinite(area) || !isfinite(extent) || extent <= 0.0)
        return geo_fail(GEO_ERR_INVALID_DATA, "cluster: the mesh has no finite extent");
    /* A surface of area A crosses about 1.5 A / h^2 cells of side h, and a
     * closed surface has twice as many triangles as vertices. */
    double cell = area > 0.0 ? sqrt(3.0 * area / (double)target_triangles) : extent / cbrt((double)target_triangles);
    cell = fmax(cell, extent / (double)((1u << CELL_BITS) - 2));

    /* The table is sized for the cells, not the vertices: a closed surface of
     * T triangles has about T / 2 vertices, and a small table stays in cache
     * (sized by the vertices it was twice as slow). */
    size_t capacity = 1024, cells_bound = (size_t)target_triangles < (size_t)mesh->vertex_count
                                              ? (size_t)target_triangles
                                              : (size_t)mesh->vertex_count;
    while (capacity < 4 * cells_bound)
        capacity <<= 1;
    cell_table t = {malloc(capacity * sizeof *t.keys), malloc(capacity * sizeof *t.ids), capacity - 1};
    uint32_t *cluster = malloc((size_t)mesh->vertex_count * sizeof *cluster);
    geo_status s = GEO_OK;
    geo_mesh *m = NULL;
    double *sums = NULL;
    if (!t.keys || !t.ids || !cluster) {
        s = geo_fail_oom();
        goto done;
    }
    uint32_t cells = 0;
    uint64_t kept = 0;
    /* The estimate is rough on open or folded surfaces: rescale the grid by
     * what a pass gave until the count is a little under the target (never
     * over it: the caller's budget is a ceiling). */
    double best = 0.0, last = 0.0;
    uint64_t best_kept = 0;
    for (int pass = 0; pass < MAX_PASSES; pass++) {
        last = cell;
        if ((cells = assign_cells(mesh, lo, cell, &t, cluster)) == UINT32_MAX) {
            cell *= 2.0;
            continue;
        }
        kept = count_kept(mesh, cluster, NULL);
        double ratio = (double)kept / (double)target_triangles;
        if (kept > 0 && kept <= target_triangles && kept > best_kept) {
            best = cell;
            best_kept = kept;
        }
        if (kept > 0 && ratio > 0.7 && ratio <= 1.0)
            break;
        cell *= kept == 0 ? 0.5 : ratio > 1.0 ? sqrt(ratio) * 1.1 : sqrt(ratio);
    }
    if (best_kept > 0 && best != last) {
        cells = assign_cells(mesh, lo, best, &t, cluster);
        kept = count_kept(mesh, cluster, NULL);
    }
    if (kept > target_triangles)
        kept = 0;
    if (kept == 0 || kept > UINT32_MAX / 3) {
        s = geo_fail(GEO_ERR_INVALID_DATA, "cluster: no triangles left at %llu target", (unsigned long long)target_triangles);
        goto done;
    }
    if ((s = geo_mesh_create(NULL, &m)) || (s = geo_mesh_reserve(m, cells, (uint32_t)kept, 3 * (uint32_t)kept)))
        goto done;
    uint32_t first;
    if ((s = geo_mesh_add_vertices(m, cells, &first)))
        goto done;
    const bool colored = mesh->colors != NULL;
    if (colored && (s = geo_mesh_enable_attributes(m, GEO_ATTR_COLOR)))
        goto done;
    const int width = colored ? 8 : 4; /* x y z count [r g b a] */
    sums = calloc((size_t)cells * (size_t)width, sizeof *sums);
    if (!sums) {
        s = geo_fail_oom();
        goto done;
    }
    for (uint32_t v = 0; v < mesh->vertex_count; v++) {
        double *acc = sums + (size_t)cluster[v] * (size_t)width;
        for (int k = 0; k < 3; k++)
            acc[k] += mesh->positions[3 * (size_t)v + k];
        acc[3] += 1.0;
        if (colored)
            for (int k = 0; k < 4; k++)
                acc[4 + k] += mesh->colors[4 * (size_t)v + k];
    }
    for (uint32_t c = 0; c < cells; c++) {
        const double *acc = sums + (size_t)c * (size_t)width;
        for (int k = 0; k < 3; k++)
            m->positions[3 * (size_t)c + k] = (float)(acc[k] / acc[3]);
        if (colored)
            for (int k = 0; k < 4; k++)
                m->colors[4 * (size_t)c + k] = (float)(acc[4 + k] / acc[3]);
    }
    uint32_t *triangles = malloc((size_t)kept * 3 * sizeof *triangles);
    if (!triangles) {
        s = geo_fail_oom();
        goto done;
    }
    count_kept(mesh, cluster, triangles);
    s = geo_mesh_add_faces(m, triangles, (uint32_t)kept, 3);
    free(triangles);
done:
    free(sums);
    free(cluster);
    free(t.keys);
    free(t.ids);
    if (s) {
        geo_mesh_destroy(m);
        return s;
    }
    *out = m;
    return GEO_OK;
}
