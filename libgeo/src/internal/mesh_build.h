/* Two ways of building an output mesh from generated points, for the
 * tessellators:
 *
 * mesh_builder (PN triangles) collects vertices and faces in plain arrays
 * sized from an estimate up front and hands them to a geo_mesh at the end;
 * border points are welded by their exact bit pattern (a welder), interior
 * points are new vertices.
 *
 * mesh_writer (bicubic patches) writes straight into a geo_mesh allocated
 * at its exact final size: a first pass with mesh == NULL only counts faces
 * and corners, the vertex numbering is known beforehand, and border
 * vertices sum their normals over the points that meet there.
 *
 * The per-point and per-cell calls are inline: the tessellators make them
 * for every grid point. Both use the allocator they are given for every
 * block, the output mesh included. */
#ifndef GEO_INTERNAL_MESH_BUILD_H
#define GEO_INTERNAL_MESH_BUILD_H

#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "geo/mesh.h"
#include "internal/hash_table.h"

/* ---- exact vertex welding ------------------------------------------------------------ */

/* Border points weld through the id table of internal/hash_table.h, keyed
 * by a position's bit pattern: only exactly equal positions merge. Shared
 * edges are made bit-identical beforehand, so no epsilon (and none of its
 * false merges) is needed. */
static inline bool welder_same(const void *positions, uint32_t v, const void *p)
{
    return memcmp((const float *)positions + (size_t)v * 3, p, 3 * sizeof(float)) == 0;
}

static inline uint64_t welder_hash(const float p[3])
{
    uint32_t k[3];
    memcpy(k, p, sizeof k);
    return hash_words3(k);
}

/* -0 and +0 must weld: a point about to be welded gets +0. */
static inline void canonical_zero(float *p)
{
    for (int d = 0; d < 3; d++)
        if (p[d] == 0.0f)
            p[d] = 0.0f;
}

/* ---- cells ----------------------------------------------------------------------- */

/* The faces of a cell once corners repeated by collapsed edges are
 * dropped, a quad split in two if asked: their corners in f, size[k] of
 * face k; faces that vanished are counted into *vanished. Returns how many
 * faces remain (0, 1 or 2). */
static inline uint32_t cell_faces(const uint32_t *c, uint32_t n, bool split_quads, uint32_t f[2][4], uint32_t size[2],
                                  uint32_t *vanished)
{
    uint32_t u[4], m = 0;
    for (uint32_t k = 0; k < n; k++) {
        bool dup = false;
        for (uint32_t q = 0; q < m; q++)
            dup = dup || u[q] == c[k];
        if (!dup)
            u[m++] = c[k];
    }
    if (m < 3) {
        (*vanished)++;
        return 0;
    }
    if (m == 4 && split_quads) {
        uint32_t t[2][4] = {{u[0], u[1], u[2]}, {u[0], u[2], u[3]}};
        memcpy(f, t, sizeof t);
        size[0] = size[1] = 3;
        return 2;
    }
    if (m == 3 && n == 4 && split_quads)
        (*vanished)++; /* a quad with one collapsed side: one of its triangles vanished */
    memcpy(f[0], u, m * sizeof *u);
    size[0] = m;
    return 1;
}

/* ---- mesh_builder: plain arrays, welded border ----------------------------------------- */

typedef struct mesh_builder {
    const geo_allocator *allocator;
    id_table weld; /* over pos, sized for weld_expected points: never grows */
    bool use_weld;
    uint32_t nv, nf, ni;
    float *pos, *normal_sum, *uv; /* 3, 3, 2 per vertex; normal_sum/uv may be NULL */
    uint32_t *idx;
    uint8_t *face_size;
    uint32_t *map; /* grid point -> vertex, scratch */
    uint32_t degenerate_faces;
    uint64_t vertex_capacity, face_capacity, index_capacity, map_capacity; /* as allocated */
} mesh_builder;

/* Room for the given vertices, faces, corners and grid points (map);
 * weld_expected sizes the welder. */
geo_status geo_mesh_builder_init(mesh_builder *b, const geo_allocator *allocator, uint64_t vertices, uint64_t faces,
                                 uint64_t corners, bool normals, bool uvs, uint64_t grid, bool weld,
                                 uint64_t weld_expected);
void geo_mesh_builder_free(mesh_builder *b);
/* The mesh (normals normalised), created with the builder's allocator. */
geo_status geo_mesh_builder_finish(mesh_builder *b, geo_mesh **out);

static inline void mesh_builder_face(mesh_builder *b, const uint32_t *c, uint32_t n)
{
    memcpy(b->idx + b->ni, c, n * sizeof(uint32_t));
    b->ni += n;
    b->face_size[b->nf++] = (uint8_t)n;
}

static inline void mesh_builder_cell(mesh_builder *b, const uint32_t *c, uint32_t n, bool split_quads)
{
    uint32_t f[2][4], size[2], faces = cell_faces(c, n, split_quads, f, size, &b->degenerate_faces);
    for (uint32_t k = 0; k < faces; k++)
        mesh_builder_face(b, f[k], size[k]);
}

/* Adds a grid point as a vertex; border points go through the welder. */
static inline void mesh_builder_vertex(mesh_builder *b, const float *p, const float *n, const float *uv, bool border,
                                       uint32_t *index)
{
    bool weld = border && b->use_weld;
    uint64_t h = 0;
    size_t slot = 0;
    uint32_t found = UINT32_MAX;
    if (weld) {
        h = welder_hash(p);
        found = id_table_find(&b->weld, h, welder_same, b->pos, p, &slot);
    }
    if (found != UINT32_MAX) {
        *index = found;
        if (n) {
            float *sum = b->normal_sum + (size_t)*index * 3;
            sum[0] += n[0];
            sum[1] += n[1];
            sum[2] += n[2];
        }
        return;
    }
    uint32_t v = b->nv++;
    memcpy(b->pos + (size_t)v * 3, p, 12);
    if (n)
        memcpy(b->normal_sum + (size_t)v * 3, n, 12);
    if (uv)
        memcpy(b->uv + (size_t)v * 2, uv, 8);
    if (weld)
        id_table_put_at(&b->weld, slot, h, v);
    *index = v;
}

/* ---- mesh_writer: the final mesh, written in place ------------------------------------ */

typedef struct mesh_writer {
    geo_mesh *mesh;
    bool split_quads;
    uint64_t nf, ni; /* faces and corners so far */
    uint32_t degenerate_faces;
    /* border vertices 0..border-1: normals summed over the patches and
     * points that meet there; whether the first one's position is in */
    uint32_t border;
    double *normal_sum;
    uint8_t *written;
    const geo_allocator *allocator;
} mesh_writer;

/* After the counting pass (nf, ni hold the exact totals, checked by the
 * caller): the mesh at its final size, created with `allocator`. */
geo_status geo_mesh_writer_init(mesh_writer *b, const geo_allocator *allocator, uint32_t vertices, uint32_t border,
                                bool normals, bool uvs);
void geo_mesh_writer_free(mesh_writer *b);
/* Normalises the border normals and hands over the mesh. */
geo_status geo_mesh_writer_finish(mesh_writer *b, uint32_t vertices, geo_mesh **out);

static inline void mesh_writer_face(mesh_writer *b, const uint32_t *c, uint32_t n)
{
    if (b->mesh) {
        memcpy(b->mesh->indices + b->ni, c, n * sizeof(uint32_t));
        b->mesh->face_offsets[b->nf + 1] = (uint32_t)(b->ni + n);
    }
    b->ni += n;
    b->nf++;
}

/* Adds a cell's face(s), dropping corners repeated by collapsed edges. */
static inline void mesh_writer_cell(mesh_writer *b, const uint32_t *c, uint32_t n)
{
    if (n == 4 && b->split_quads && c[0] != c[1] && c[0] != c[2] && c[0] != c[3] && c[1] != c[2] && c[1] != c[3] &&
        c[2] != c[3]) {
        uint32_t t[6] = {c[0], c[1], c[2], c[0], c[2], c[3]};
        mesh_writer_face(b, t, 3);
        mesh_writer_face(b, t + 3, 3);
        return;
    }
    uint32_t f[2][4], size[2], faces = cell_faces(c, n, b->split_quads, f, size, &b->degenerate_faces);
    for (uint32_t q = 0; q < faces; q++)
        mesh_writer_face(b, f[q], size[q]);
}

/* A border grid point's contribution to its vertex: the first point to
 * reach a vertex gives its position (and uv); normals add up. */
static inline void mesh_writer_vertex(mesh_writer *b, uint32_t v, const float *p, const float *n, const float *uv)
{
    geo_mesh *m = b->mesh;
    if (!b->written[v]) {
        b->written[v] = 1;
        memcpy(m->positions + (size_t)v * 3, p, 12);
        if (uv)
            memcpy(m->uvs + (size_t)v * 2, uv, 8);
    }
    if (n)
        for (int d = 0; d < 3; d++)
            b->normal_sum[(size_t)v * 3 + d] += n[d];
}

#endif
