/* What the mesh processing modules (validate, weld, normals) share: the
 * corner ring, half-edges bucketed by endpoint, a face's vector area.
 *
 * Everything built on them runs in time linear in the corner count (plus
 * inverse-Ackermann union-find factors): edges are grouped by bucketing
 * half-edges on their smaller endpoint (a counting sort, then tiny
 * per-bucket sorts), vertex identity is found by hashing
 * (internal/hash_table.h), and scratch arrays are a handful of flat
 * allocations per call through the mesh's allocator, never one per vertex
 * or face. */
#ifndef GEO_INTERNAL_MESH_TOPOLOGY_H
#define GEO_INTERNAL_MESH_TOPOLOGY_H

#include <stdint.h>

#include "geo/mesh.h"

/* The corner after c in its face, so half-edge c runs from indices[c] to
 * indices[next(c)]. Triangle meshes compute it; polygon meshes keep a table.
 * (Every face has >= 3 corners, so 3 * face_count corners means all
 * triangles.) */
typedef struct corner_ring {
    uint32_t *next; /* NULL for triangle meshes */
    uint32_t corners;
} corner_ring;

static inline uint32_t ring_next(const corner_ring *r, uint32_t c)
{
    return r->next ? r->next[c] : (c % 3 == 2 ? c - 2 : c + 1);
}

geo_status geo_corner_ring_build(const geo_mesh *m, corner_ring *r);
void geo_corner_ring_free(const geo_mesh *m, corner_ring *r);

/* Half-edges grouped by their smaller endpoint key: bucket u holds entries
 * (other endpoint << 32 | corner) sorted, so each run of equal "other"
 * endpoints is one undirected edge and its length the number of faces using
 * it. `key` maps vertices to the identity edges are built on (NULL: the
 * vertex index itself); half-edges whose endpoints share a key are skipped. */
typedef struct edge_buckets {
    uint32_t keys;
    uint32_t *offsets; /* keys + 1 */
    uint64_t *entries;
    uint32_t count;
} edge_buckets;
geo_status geo_edge_buckets_build(const geo_mesh *m, const corner_ring *ring, const uint32_t *key, uint32_t keys,
                                  edge_buckets *eb);
void geo_edge_buckets_free(const geo_mesh *m, edge_buckets *eb);

/* Where the run starting at entries[b] ends (exclusive, at most e): the
 * sorted entries of a bucket whose high words (the other endpoint, or
 * another key) equal entries[b]'s. In edge buckets a run is one undirected
 * edge and its length the number of faces using it. */
static inline uint32_t key_run_end(const uint64_t *entries, uint32_t b, uint32_t e)
{
    uint32_t run = b + 1;
    while (run < e && (entries[run] >> 32) == (entries[b] >> 32))
        run++;
    return run;
}

/* Ascending; insertion sort for the tiny runs of a bucket, qsort beyond. */
void geo_sort_u64(uint64_t *v, uint32_t n);

/* Vector area of a face times two: its direction is the face normal, its
 * length twice the area. Newell's method (sum over edges of
 * (y_i - y_j)(z_i + z_j), ...) is exact for planar polygons and a
 * least-squares normal for warped ones; for a triangle it reduces to one
 * cross product, computed directly so collinear corners give exactly zero.
 * Coordinates are taken relative to the first corner, in double, to avoid
 * cancellation far from the origin. */
static inline void face_vector_area(const float *pos, const uint32_t *c, uint32_t n, double out[3])
{
    const float *p0 = pos + (size_t)c[0] * 3;
    if (n == 3) {
        const float *p1 = pos + (size_t)c[1] * 3, *p2 = pos + (size_t)c[2] * 3;
        double ax = (double)p1[0] - p0[0], ay = (double)p1[1] - p0[1], az = (double)p1[2] - p0[2];
        double bx = (double)p2[0] - p0[0], by = (double)p2[1] - p0[1], bz = (double)p2[2] - p0[2];
        out[0] = ay * bz - az * by;
        out[1] = az * bx - ax * bz;
        out[2] = ax * by - ay * bx;
        return;
    }
    double nx = 0, ny = 0, nz = 0;
    double px = 0, py = 0, pz = 0; /* corner i relative to corner 0 */
    for (uint32_t i = 0; i < n; i++) {
        const float *q = pos + (size_t)c[i + 1 < n ? i + 1 : 0] * 3;
        double qx = (double)q[0] - p0[0], qy = (double)q[1] - p0[1], qz = (double)q[2] - p0[2];
        nx += (py - qy) * (pz + qz);
        ny += (pz - qz) * (px + qx);
        nz += (px - qx) * (py + qy);
        px = qx;
        py = qy;
        pz = qz;
    }
    out[0] = nx;
    out[1] = ny;
    out[2] = nz;
}

#endif
