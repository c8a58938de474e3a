/* Subdivision surfaces: Catmull-Clark and Loop, in C and through OpenSubdiv. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geo/opensubdiv.h"
#include "geo/subdivide.h"
#include "internal/enum_names.h"
#include "internal/error.h"
#include "internal/memory_limit.h"

#define DEFAULT_MAX_FACES (1ull << 26)

static const char *const scheme_names[] = {[GEO_SUBDIVISION_CATMULL_CLARK] = "catmark",
                                           [GEO_SUBDIVISION_LOOP] = "loop"};
static const char *const backend_names[] = {[GEO_SUBDIVISION_AUTO] = "auto", [GEO_SUBDIVISION_BUILTIN] = "builtin",
                                            [GEO_SUBDIVISION_OPENSUBDIV] = "opensubdiv"};

const char *geo_subdivision_scheme_name(geo_subdivision_scheme scheme)
{
    return geo_enum_name(scheme_names, GEO_COUNT_OF(scheme_names), (int)scheme);
}

geo_status geo_subdivision_scheme_from_name(const char *name, geo_subdivision_scheme *out)
{
    /* OpenSubdiv's name for the scheme, and the one people say */
    if (strcmp(name, "catmull-clark") == 0)
        name = "catmark";
    int value = 0;
    geo_status s = geo_enum_from_name(scheme_names, GEO_COUNT_OF(scheme_names), "scheme", name, &value);
    if (!s)
        *out = (geo_subdivision_scheme)value;
    return s;
}

const char *geo_subdivision_backend_name(geo_subdivision_backend backend)
{
    return geo_enum_name(backend_names, GEO_COUNT_OF(backend_names), (int)backend);
}

geo_status geo_subdivision_backend_from_name(const char *name, geo_subdivision_backend *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(backend_names, GEO_COUNT_OF(backend_names), "backend", name, &value);
    if (!s)
        *out = (geo_subdivision_backend)value;
    return s;
}

geo_subdivide_options geo_subdivide_options_default(void)
{
    geo_subdivide_options o;
    memset(&o, 0, sizeof o);
    o.level = 1;
    return o;
}

void geo_subdivision_result_free(geo_subdivision_result *r)
{
    if (!r)
        return;
    free(r->positions);
    free(r->normals);
    free(r->face_offsets);
    free(r->indices);
    free(r->corner_uvs);
    memset(r, 0, sizeof *r);
}

uint64_t geo_subdivide_estimate(const geo_mesh *m, geo_subdivision_scheme scheme, uint32_t level)
{
    uint64_t faces;
    if (scheme == GEO_SUBDIVISION_LOOP) {
        faces = geo_mesh_triangle_count(m);
        for (uint32_t l = 0; l < level; l++) {
            if (faces > (UINT64_MAX >> 2))
                return UINT64_MAX;
            faces *= 4;
        }
    } else {
        faces = m->face_offsets[m->face_count]; /* the first level makes one quad per corner */
        for (uint32_t l = 1; l < level; l++) {
            if (faces > (UINT64_MAX >> 2))
                return UINT64_MAX;
            faces *= 4;
        }
    }
    return faces;
}

/* Bytes at the peak of a refinement to `faces` faces: the working levels
 * (the last and the one before it, doubles, with their topology tables),
 * the refined soup and the output mesh built from it. Vertices are bounded
 * from the faces: a Catmull-Clark level adds at most an edge point and a
 * face point per quad corner, so V <= V0 + 2F; Loop adds an edge point per
 * edge, V <= V0 + F. With UVs the output splits vertices per corner. */
static uint64_t subdivide_bytes(const geo_mesh *m, geo_subdivision_scheme scheme, uint64_t faces)
{
    bool loop = scheme == GEO_SUBDIVISION_LOOP, uv = m->uvs != NULL;
    uint64_t corners = geo_sat_mul(faces, loop ? 3 : 4);
    uint64_t verts = geo_sat_add(m->vertex_count, geo_sat_mul(faces, loop ? 1 : 2));
    uint64_t level = geo_sat_mul(verts, 24);
    level = geo_sat_mul_add(level, corners, 4 + 16 + (uv ? 16 : 0)); /* indices, rings and edges, uvs */
    level = geo_sat_mul_add(level, faces, 4);
    uint64_t b = geo_sat_add(level, level / 4);                      /* this level and the previous one */
    b = geo_sat_mul_add(b, verts, 24);                               /* the soup: positions, normals */
    b = geo_sat_mul_add(b, corners, 4 + 8 + (uv ? 8 : 0));           /* indices, corner map, uvs */
    b = geo_sat_mul_add(b, faces, 4);
    b = geo_sat_mul_add(b, uv ? corners : verts, 12 + 12 + (uv ? 8 : 0)); /* the output mesh */
    b = geo_sat_mul_add(b, corners, 4);
    b = geo_sat_mul_add(b, faces, 4);
    return b;
}

/* ---- the C implementation ----------------------------------------------------- */

/* Working level: positions (double), faces in CSR, optional per-corner uvs. */
typedef struct level_mesh {
    uint32_t nv, nf;
    double *p;
    uint32_t *off, *idx;
    double *uv; /* 2 per corner or NULL */
} level_mesh;

static void level_free(level_mesh *m)
{
    free(m->p);
    free(m->off);
    free(m->idx);
    free(m->uv);
    memset(m, 0, sizeof *m);
}

/* Unique undirected edges: corner c (edge from its vertex to the next in
 * its face) -> edge id; per edge the endpoints, face count and up to two
 * incident corners. */
typedef struct edge_table {
    uint32_t ne;
    uint32_t *corner_edge; /* per corner */
    uint32_t *a, *b;       /* endpoints */
    uint32_t *count;       /* faces using the edge */
    uint32_t *c0, *c1;     /* first two corners using it */
    uint32_t *corner_face; /* per corner */
} edge_table;

static void edges_free(edge_table *e)
{
    free(e->corner_edge);
    free(e->a);
    free(e->b);
    free(e->count);
    free(e->c0);
    free(e->c1);
    free(e->corner_face);
    memset(e, 0, sizeof *e);
}

typedef struct key_corner {
    uint64_t key;
    uint32_t corner;
} key_corner;

static int key_cmp(const void *x, const void *y)
{
    const key_corner *a = x, *b = y;
    if (a->key != b->key)
        return a->key < b->key ? -1 : 1;
    return a->corner < b->corner ? -1 : a->corner > b->corner;
}

static uint32_t next_corner(const level_mesh *m, const uint32_t *cf, uint32_t c)
{
    uint32_t f = cf[c];
    return c + 1 < m->off[f + 1] ? c + 1 : m->off[f];
}

static geo_status edges_build(const level_mesh *m, edge_table *e)
{
    memset(e, 0, sizeof *e);
    uint32_t nc = m->off[m->nf];
    key_corner *k = malloc((size_t)nc * sizeof *k);
    e->corner_edge = malloc((size_t)nc * 4);
    e->corner_face = malloc((size_t)nc * 4);
    if (!k || !e->corner_edge || !e->corner_face) {
        free(k);
        edges_free(e);
        return geo_fail_oom();
    }
    for (uint32_t f = 0; f < m->nf; f++)
        for (uint32_t c = m->off[f]; c < m->off[f + 1]; c++)
            e->corner_face[c] = f;
    /* Sorted by (lo, hi, corner) with two stable counting passes over the
     * vertex ids (by hi, then by lo): linear time, where a comparison sort
     * was most of a level's cost. */
    key_corner *tmp = malloc((size_t)nc * sizeof *tmp + 8);
    uint32_t *bucket = calloc((size_t)m->nv + 1, sizeof(uint32_t));
    if (!tmp || !bucket) {
        free(k);
        free(tmp);
        free(bucket);
        edges_free(e);
        return geo_fail_oom();
    }
    for (uint32_t c = 0; c < nc; c++) {
        uint32_t a = m->idx[c], b = m->idx[next_corner(m, e->corner_face, c)];
        uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
        tmp[c].key = (uint64_t)lo << 32 | hi;
        tmp[c].corner = c;
    }
    for (int pass = 0; pass < 2; pass++) {
        key_corner *src = pass ? k : tmp, *dst = pass ? tmp : k;
        memset(bucket, 0, ((size_t)m->nv + 1) * sizeof(uint32_t));
        for (uint32_t c = 0; c < nc; c++)
            bucket[pass ? (uint32_t)(src[c].key >> 32) : (uint32_t)src[c].key]++;
        uint32_t sum = 0;
        for (uint32_t v = 0; v <= m->nv; v++) {
            uint32_t n = bucket[v];
            bucket[v] = sum;
            sum += n;
        }
        for (uint32_t c = 0; c < nc; c++)
            dst[bucket[pass ? (uint32_t)(src[c].key >> 32) : (uint32_t)src[c].key]++] = src[c];
    }
    memcpy(k, tmp, (size_t)nc * sizeof *k);
    free(tmp);
    free(bucket);
    uint32_t ne = 0;
    for (uint32_t i = 0; i < nc; i++)
        ne += i == 0 || k[i].key != k[i - 1].key;
    e->ne = ne;
    e->a = malloc((size_t)ne * 4);
    e->b = malloc((size_t)ne * 4);
    e->count = calloc(ne ? ne : 1, 4);
    e->c0 = malloc((size_t)ne * 4 + 4);
    e->c1 = malloc((size_t)ne * 4 + 4);
    if (!e->a || !e->b || !e->count || !e->c0 || !e->c1) {
        free(k);
        edges_free(e);
        return geo_fail_oom();
    }
    uint32_t id = UINT32_MAX;
    for (uint32_t i = 0; i < nc; i++) {
        if (i == 0 || k[i].key != k[i - 1].key) {
            id++;
            e->a[id] = (uint32_t)(k[i].key >> 32);
            e->b[id] = (uint32_t)k[i].key;
            e->c0[id] = k[i].corner;
        } else if (e->count[id] == 1) {
            e->c1[id] = k[i].corner;
        }
        e->count[id]++;
        e->corner_edge[k[i].corner] = id;
    }
    free(k);
    return GEO_OK;
}

/* Per vertex: neighbour sum and count over edges, and the boundary
 * neighbours (edges with one face, or more than two). A vertex with exactly
 * two boundary edges follows the boundary curve; with one or more than two
 * it is a corner and stays put. */
typedef struct vertex_ring {
    double *nsum, *bsum;
    uint32_t *n, *nb, *nf; /* neighbours, boundary neighbours, incident faces */
} vertex_ring;

static void ring_free(vertex_ring *r)
{
    free(r->nsum);
    free(r->bsum);
    free(r->n);
    free(r->nb);
    free(r->nf);
    memset(r, 0, sizeof *r);
}

/* A boundary vertex of a single face is a corner and stays put
 * (OpenSubdiv's VTX_BOUNDARY_EDGE_AND_CORNER). */
static bool on_boundary_curve(const vertex_ring *r, uint32_t v)
{
    return r->nb[v] == 2 && r->nf[v] > 1;
}

static geo_status ring_build(const level_mesh *m, const edge_table *e, vertex_ring *r)
{
    r->nsum = calloc((size_t)m->nv * 3 + 1, sizeof(double));
    r->bsum = calloc((size_t)m->nv * 3 + 1, sizeof(double));
    r->n = calloc((size_t)m->nv + 1, 4);
    r->nb = calloc((size_t)m->nv + 1, 4);
    r->nf = calloc((size_t)m->nv + 1, 4);
    if (!r->nsum || !r->bsum || !r->n || !r->nb || !r->nf) {
        ring_free(r);
        return geo_fail_oom();
    }
    for (uint32_t c = 0; c < m->off[m->nf]; c++)
        r->nf[m->idx[c]]++;
    for (uint32_t i = 0; i < e->ne; i++) {
        uint32_t a = e->a[i], b = e->b[i];
        bool boundary = e->count[i] != 2;
        for (int d = 0; d < 3; d++) {
            r->nsum[(size_t)a * 3 + d] += m->p[(size_t)b * 3 + d];
            r->nsum[(size_t)b * 3 + d] += m->p[(size_t)a * 3 + d];
            if (boundary) {
                r->bsum[(size_t)a * 3 + d] += m->p[(size_t)b * 3 + d];
                r->bsum[(size_t)b * 3 + d] += m->p[(size_t)a * 3 + d];
            }
        }
        r->n[a]++;
        r->n[b]++;
        if (boundary) {
            r->nb[a]++;
            r->nb[b]++;
        }
    }
    return GEO_OK;
}

/* The edges and the vertices' one-rings, which every stencil reads. */
static geo_status neighbourhood_build(const level_mesh *m, edge_table *e, vertex_ring *r)
{
    memset(r, 0, sizeof *r);
    geo_status s = edges_build(m, e);
    if (!s && (s = ring_build(m, e, r)))
        edges_free(e);
    return s;
}

static void neighbourhood_free(edge_table *e, vertex_ring *r)
{
    ring_free(r);
    edges_free(e);
}

/* The vertex rules outside a scheme's interior, the same for Loop and
 * Catmull-Clark: a vertex on the boundary curve follows the curve's cubic
 * B-spline (refinement mask 1/8 3/4 1/8, limit mask 1/6 4/6 1/6); a corner
 * or non-manifold vertex stays put. */
static void boundary_vertex_point(const vertex_ring *r, uint32_t v, const double *p, bool limit, double *q)
{
    const double *bsum = r->bsum + (size_t)v * 3;
    if (!on_boundary_curve(r, v))
        memcpy(q, p, 3 * sizeof(double));
    else if (limit)
        for (int d = 0; d < 3; d++)
            q[d] = (4.0 * p[d] + bsum[d]) / 6.0;
    else
        for (int d = 0; d < 3; d++)
            q[d] = 0.75 * p[d] + 0.125 * bsum[d];
}

/* Loop's weight for the one-ring of an interior vertex of valence n. */
static double loop_beta(uint32_t n)
{
    double c = 3.0 / 8.0 + 0.25 * cos(2.0 * 3.14159265358979323846 / (double)n);
    return (5.0 / 8.0 - c * c) / (double)n;
}

static geo_status alloc_level(level_mesh *o, uint32_t nv, uint32_t nf, uint64_t corners, bool uv)
{
    memset(o, 0, sizeof *o);
    if (corners > UINT32_MAX || nv == UINT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "subdivide: more than 2^32 corners");
    o->nv = nv;
    o->nf = nf;
    o->p = malloc((size_t)nv * 3 * sizeof(double) + 8);
    o->off = malloc(((size_t)nf + 1) * 4);
    o->idx = malloc((size_t)corners * 4 + 4);
    o->uv = uv ? malloc((size_t)corners * 2 * sizeof(double) + 8) : NULL;
    if (!o->p || !o->off || !o->idx || (uv && !o->uv)) {
        level_free(o);
        return geo_fail_oom();
    }
    return GEO_OK;
}

static geo_status loop_level(const level_mesh *m, level_mesh *o)
{
    edge_table e;
    vertex_ring r;
    geo_status s = neighbourhood_build(m, &e, &r);
    if (s)
        return s;
    s = alloc_level(o, m->nv + e.ne, m->nf * 4, (uint64_t)m->nf * 12, m->uv != NULL);
    if (s) {
        neighbourhood_free(&e, &r);
        return s;
    }
    for (uint32_t v = 0; v < m->nv; v++) {
        const double *p = m->p + (size_t)v * 3;
        double *q = o->p + (size_t)v * 3;
        if (r.nb[v] == 0 && r.n[v] > 0) {
            double beta = loop_beta(r.n[v]);
            for (int d = 0; d < 3; d++)
                q[d] = (1.0 - r.n[v] * beta) * p[d] + beta * r.nsum[(size_t)v * 3 + d];
        } else {
            boundary_vertex_point(&r, v, p, false, q);
        }
    }
    for (uint32_t i = 0; i < e.ne; i++) {
        const double *a = m->p + (size_t)e.a[i] * 3, *b = m->p + (size_t)e.b[i] * 3;
        double *q = o->p + ((size_t)m->nv + i) * 3;
        if (e.count[i] == 2) {
            /* 3/8 of the ends, 1/8 of the two opposite corners */
            uint32_t c0 = e.c0[i], c1 = e.c1[i];
            const double *x = m->p + (size_t)m->idx[next_corner(m, e.corner_face, next_corner(m, e.corner_face, c0))] * 3;
            const double *y = m->p + (size_t)m->idx[next_corner(m, e.corner_face, next_corner(m, e.corner_face, c1))] * 3;
            for (int d = 0; d < 3; d++)
                q[d] = 0.375 * (a[d] + b[d]) + 0.125 * (x[d] + y[d]);
        } else {
            for (int d = 0; d < 3; d++)
                q[d] = 0.5 * (a[d] + b[d]);
        }
    }
    for (uint32_t f = 0; f < m->nf; f++) {
        uint32_t c = m->off[f];
        uint32_t v[3] = {m->idx[c], m->idx[c + 1], m->idx[c + 2]};
        uint32_t ev[3] = {m->nv + e.corner_edge[c], m->nv + e.corner_edge[c + 1], m->nv + e.corner_edge[c + 2]};
        /* corners: (v0, e01, e20), (e01, v1, e12), (e20, e12, v2), (e01, e12, e20) */
        uint32_t t[12] = {v[0], ev[0], ev[2], ev[0], v[1], ev[1], ev[2], ev[1], v[2], ev[0], ev[1], ev[2]};
        memcpy(o->idx + (size_t)f * 12, t, sizeof t);
        if (m->uv) {
            const double *u0 = m->uv + (size_t)c * 2, *u1 = u0 + 2, *u2 = u0 + 4;
            double m01[2] = {0.5 * (u0[0] + u1[0]), 0.5 * (u0[1] + u1[1])};
            double m12[2] = {0.5 * (u1[0] + u2[0]), 0.5 * (u1[1] + u2[1])};
            double m20[2] = {0.5 * (u2[0] + u0[0]), 0.5 * (u2[1] + u0[1])};
            const double *uvs[12] = {u0, m01, m20, m01, u1, m12, m20, m12, u2, m01, m12, m20};
            for (int k = 0; k < 12; k++)
                memcpy(o->uv + ((size_t)f * 12 + k) * 2, uvs[k], 2 * sizeof(double));
        }
    }
    for (uint32_t f = 0; f <= o->nf; f++)
        o->off[f] = f * 3;
    neighbourhood_free(&e, &r);
    return GEO_OK;
}

static geo_status catmark_level(const level_mesh *m, level_mesh *o)
{
    edge_table e;
    vertex_ring r;
    geo_status s = neighbourhood_build(m, &e, &r);
    if (s)
        return s;
    uint32_t nc = m->off[m->nf];
    double *fsum = calloc((size_t)m->nv * 3 + 1, sizeof(double)); /* sum of adjacent face points */
    uint32_t *fcount = calloc((size_t)m->nv + 1, 4);
    s = !fsum || !fcount ? geo_fail_oom() : alloc_level(o, m->nv + e.ne + m->nf, nc, (uint64_t)nc * 4, m->uv != NULL);
    if (s) {
        free(fsum);
        free(fcount);
        neighbourhood_free(&e, &r);
        return s;
    }
    uint32_t fp0 = m->nv + e.ne;
    for (uint32_t f = 0; f < m->nf; f++) {
        double *q = o->p + ((size_t)fp0 + f) * 3;
        q[0] = q[1] = q[2] = 0;
        uint32_t n = m->off[f + 1] - m->off[f];
        for (uint32_t c = m->off[f]; c < m->off[f + 1]; c++)
            for (int d = 0; d < 3; d++)
                q[d] += m->p[(size_t)m->idx[c] * 3 + d];
        for (int d = 0; d < 3; d++)
            q[d] /= (double)n;
        for (uint32_t c = m->off[f]; c < m->off[f + 1]; c++) {
            uint32_t v = m->idx[c];
            for (int d = 0; d < 3; d++)
                fsum[(size_t)v * 3 + d] += q[d];
            fcount[v]++;
        }
    }
    for (uint32_t i = 0; i < e.ne; i++) {
        const double *a = m->p + (size_t)e.a[i] * 3, *b = m->p + (size_t)e.b[i] * 3;
        double *q = o->p + ((size_t)m->nv + i) * 3;
        if (e.count[i] == 2) {
            const double *f0 = o->p + ((size_t)fp0 + e.corner_face[e.c0[i]]) * 3;
            const double *f1 = o->p + ((size_t)fp0 + e.corner_face[e.c1[i]]) * 3;
            for (int d = 0; d < 3; d++)
                q[d] = 0.25 * (a[d] + b[d] + f0[d] + f1[d]);
        } else {
            for (int d = 0; d < 3; d++)
                q[d] = 0.5 * (a[d] + b[d]);
        }
    }
    for (uint32_t v = 0; v < m->nv; v++) {
        const double *p = m->p + (size_t)v * 3;
        double *q = o->p + (size_t)v * 3;
        uint32_t n = r.n[v];
        if (r.nb[v] == 0 && n > 0 && fcount[v] == n) {
            /* ((n-2) P + Q + F) / n with Q, F the averages of the neighbours and face points */
            for (int d = 0; d < 3; d++)
                q[d] = ((double)(n - 2) * p[d] + r.nsum[(size_t)v * 3 + d] / n + fsum[(size_t)v * 3 + d] / n) / n;
        } else {
            boundary_vertex_point(&r, v, p, false, q);
        }
    }
    uint32_t oc = 0;
    for (uint32_t f = 0; f < m->nf; f++) {
        uint32_t b0 = m->off[f], n = m->off[f + 1] - b0;
        double fuv[2] = {0, 0};
        if (m->uv) {
            for (uint32_t c = b0; c < b0 + n; c++) {
                fuv[0] += m->uv[(size_t)c * 2] / n;
                fuv[1] += m->uv[(size_t)c * 2 + 1] / n;
            }
        }
        for (uint32_t k = 0; k < n; k++) {
            uint32_t c = b0 + k, prev = b0 + (k + n - 1) % n, next = b0 + (k + 1) % n;
            uint32_t quad[4] = {m->idx[c], m->nv + e.corner_edge[c], fp0 + f, m->nv + e.corner_edge[prev]};
            memcpy(o->idx + oc, quad, sizeof quad);
            if (m->uv) {
                const double *uc = m->uv + (size_t)c * 2, *un = m->uv + (size_t)next * 2, *up = m->uv + (size_t)prev * 2;
                double q[8] = {uc[0], uc[1], 0.5 * (uc[0] + un[0]), 0.5 * (uc[1] + un[1]), fuv[0], fuv[1],
                               0.5 * (uc[0] + up[0]), 0.5 * (uc[1] + up[1])};
                memcpy(o->uv + (size_t)oc * 2, q, sizeof q);
            }
            oc += 4;
        }
    }
    for (uint32_t f = 0; f <= o->nf; f++)
        o->off[f] = f * 4;
    free(fsum);
    free(fcount);
    neighbourhood_free(&e, &r);
    return GEO_OK;
}

/* Limit positions by the schemes' masks (no ordered ring needed). */
static geo_status builtin_limit(level_mesh *m, bool loop)
{
    edge_table e;
    vertex_ring r;
    geo_status s = neighbourhood_build(m, &e, &r);
    if (s)
        return s;
    double *diag = loop ? NULL : calloc((size_t)m->nv * 3 + 1, sizeof(double));
    double *out = malloc((size_t)m->nv * 3 * sizeof(double) + 8);
    if ((!loop && !diag) || !out) {
        free(diag);
        free(out);
        neighbourhood_free(&e, &r);
        return geo_fail_oom();
    }
    if (!loop) /* sum of the opposite corner of every quad around each vertex */
        for (uint32_t f = 0; f < m->nf; f++)
            for (uint32_t k = 0; k < 4; k++) {
                uint32_t v = m->idx[m->off[f] + k], opp = m->idx[m->off[f] + (k + 2) % 4];
                for (int d = 0; d < 3; d++)
                    diag[(size_t)v * 3 + d] += m->p[(size_t)opp * 3 + d];
            }
    for (uint32_t v = 0; v < m->nv; v++) {
        const double *p = m->p + (size_t)v * 3;
        double *q = out + (size_t)v * 3;
        uint32_t n = r.n[v];
        if (r.nb[v] == 0 && n > 0) {
            if (loop) {
                double chi = 1.0 / (3.0 / (8.0 * loop_beta(n)) + n);
                for (int d = 0; d < 3; d++)
                    q[d] = (1.0 - n * chi) * p[d] + chi * r.nsum[(size_t)v * 3 + d];
            } else {
                for (int d = 0; d < 3; d++)
                    q[d] = ((double)n * n * p[d] + 4.0 * r.nsum[(size_t)v * 3 + d] + diag[(size_t)v * 3 + d]) /
                           ((double)n * (n + 5));
            }
        } else {
            boundary_vertex_point(&r, v, p, true, q);
        }
    }
    free(m->p);
    m->p = out;
    free(diag);
    neighbourhood_free(&e, &r);
    return GEO_OK;
}

static geo_status builtin_refine(int scheme, uint32_t level, bool limit, level_mesh *cur, geo_subdivision_result *out)
{
    geo_status s = GEO_OK;
    for (uint32_t l = 0; l < level && !s; l++) {
        level_mesh next;
        s = scheme == 1 ? loop_level(cur, &next) : catmark_level(cur, &next);
        if (!s) {
            level_free(cur);
            *cur = next;
        }
    }
    if (!s && limit)
        s = builtin_limit(cur, scheme == 1);
    if (s)
        return s;
    memset(out, 0, sizeof *out);
    uint32_t nc = cur->off[cur->nf];
    out->vertex_count = cur->nv;
    out->face_count = cur->nf;
    out->positions = malloc((size_t)cur->nv * 12 + 4);
    out->corner_uvs = cur->uv ? malloc((size_t)nc * 8 + 4) : NULL;
    if (!out->positions || (cur->uv && !out->corner_uvs)) {
        geo_subdivision_result_free(out);
        return geo_fail_oom();
    }
    for (size_t i = 0; i < (size_t)cur->nv * 3; i++)
        out->positions[i] = (float)cur->p[i];
    if (cur->uv)
        for (size_t i = 0; i < (size_t)nc * 2; i++)
            out->corner_uvs[i] = (float)cur->uv[i];
    out->face_offsets = cur->off;
    out->indices = cur->idx;
    cur->off = cur->idx = NULL;
    return GEO_OK;
}

/* ---- the public entry ---------------------------------------------------------- */

/* Output vertices: one per distinct (position vertex, uv) pair. */
/* The result belongs with its source: it is made with the source mesh's allocator. */
static geo_status build_mesh(const geo_subdivision_result *r, const geo_allocator *allocator, geo_mesh **out)
{
    geo_mesh *m;
    geo_status s = geo_mesh_create(allocator, &m);
    if (s)
        return s;
    uint32_t nc = r->face_offsets[r->face_count];
    unsigned attrs = (r->normals ? GEO_ATTR_NORMAL : 0u) | (r->corner_uvs ? GEO_ATTR_UV : 0u);
    uint32_t *corner_vertex = NULL;
    if (!r->corner_uvs) {
        s = geo_mesh_reserve(m, r->vertex_count, r->face_count, nc);
        if (!s)
            s = geo_mesh_add_vertices(m, r->vertex_count, NULL);
        if (!s && attrs)
            s = geo_mesh_enable_attributes(m, attrs);
        if (!s) {
            memcpy(m->positions, r->positions, (size_t)r->vertex_count * 12);
            if (r->normals)
                memcpy(m->normals, r->normals, (size_t)r->vertex_count * 12);
        }
    } else {
        /* sort corners by (vertex, uv bits) and give each distinct pair a vertex */
        key_corner *k = malloc((size_t)nc * sizeof *k + 8);
        corner_vertex = malloc((size_t)nc * 4 + 4);
        if (!k || !corner_vertex)
            s = geo_fail_oom();
        for (uint32_t c = 0; c < nc && !s; c++) {
            uint32_t ub[2];
            memcpy(ub, r->corner_uvs + (size_t)c * 2, 8);
            k[c].key = (uint64_t)r->indices[c] << 32 | (uint32_t)((ub[0] * 0x9e3779b1u) ^ ub[1]);
            k[c].corner = c;
        }
        if (!s)
            qsort(k, nc, sizeof *k, key_cmp);
        if (!s)
            s = geo_mesh_reserve(m, nc / 2 + 16, r->face_count, nc);
        if (!s)
            s = geo_mesh_enable_attributes(m, attrs);
        uint32_t prev_corner = UINT32_MAX;
        for (uint32_t i = 0; i < nc && !s; i++) {
            uint32_t c = k[i].corner;
            bool same = prev_corner != UINT32_MAX && r->indices[prev_corner] == r->indices[c] &&
                        memcmp(r->corner_uvs + (size_t)prev_corner * 2, r->corner_uvs + (size_t)c * 2, 8) == 0;
            if (!same) {
                /* a hash collision can interleave equal pairs; scan back over equal keys */
                for (uint32_t j = i; j-- > 0 && k[j].key == k[i].key;) {
                    uint32_t cj = k[j].corner;
                    if (r->indices[cj] == r->indices[c] &&
                        memcmp(r->corner_uvs + (size_t)cj * 2, r->corner_uvs + (size_t)c * 2, 8) == 0) {
                        corner_vertex[c] = corner_vertex[cj];
                        same = true;
                        break;
                    }
                }
                if (same) {
                    prev_corner = c;
                    continue;
                }
                const float *p = r->positions + (size_t)r->indices[c] * 3;
                uint32_t v;
                s = geo_mesh_add_vertex(m, p[0], p[1], p[2], &v);
                if (s)
                    break;
                if (r->normals)
                    memcpy(m->normals + (size_t)v * 3, r->normals + (size_t)r->indices[c] * 3, 12);
                memcpy(m->uvs + (size_t)v * 2, r->corner_uvs + (size_t)c * 2, 8);
                corner_vertex[c] = v;
            } else {
                corner_vertex[c] = corner_vertex[prev_corner];
            }
            prev_corner = c;
        }
        free(k);
    }
    for (uint32_t f = 0; f < r->face_count && !s; f++) {
        uint32_t b = r->face_offsets[f], n = r->face_offsets[f + 1] - b;
        uint32_t tmp[64];
        const uint32_t *corners = r->indices + b;
        if (corner_vertex) {
            for (uint32_t k2 = 0; k2 < n && k2 < 64; k2++)
                tmp[k2] = corner_vertex[b + k2];
            corners = tmp;
        }
        s = geo_mesh_add_face(m, corners, n);
    }
    free(corner_vertex);
    if (s) {
        geo_mesh_destroy(m);
        return s;
    }
    *out = m;
    return GEO_OK;
}

/* A refined vertex or normal that is not finite comes from the input:
 * coordinates so large that the refinement's (or the limit tangents') float
 * arithmetic overflows. Said here, about the input, so a writer never
 * reports it as a fault of the output file. */
static geo_status check_finite(const geo_mesh *in, const geo_mesh *m)
{
    for (uint32_t v = 0; v < m->vertex_count; v++)
        for (int d = 0; d < 3; d++) {
            bool pos = isfinite(m->positions[(size_t)v * 3 + d]);
            if (pos && (!m->normals || isfinite(m->normals[(size_t)v * 3 + d])))
                continue;
            double big = 0;
            for (size_t i = 0; i < (size_t)in->vertex_count * 3; i++)
                big = fabs(in->positions[i]) > big ? fabs(in->positions[i]) : big;
            return geo_fail(GEO_ERR_INVALID_DATA,
                            "subdivide: the input's coordinates (up to %g) overflow float arithmetic: refined "
                            "vertex %u has a non-finite %s; scale the mesh down",
                            big, v, pos ? "limit normal" : "position");
        }
    return GEO_OK;
}

geo_status geo_mesh_subdivide(const geo_mesh *mesh, const geo_subdivide_options *options, geo_mesh **out,
                              geo_subdivide_stats *stats)
{
    *out = NULL;
    geo_subdivide_options o = options ? *options : geo_subdivide_options_default();
    if (o.level == 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "subdivide: level must be at least 1");
    if (o.scheme != GEO_SUBDIVISION_CATMULL_CLARK && o.scheme != GEO_SUBDIVISION_LOOP)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "subdivide: unknown scheme %d", (int)o.scheme);
    geo_status s = geo_mesh_check(mesh);
    if (s)
        return s;
    if (mesh->face_count == 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "subdivide: the mesh has no faces");
    uint64_t limit = o.max_faces ? o.max_faces : DEFAULT_MAX_FACES;
    uint64_t est = o.level > 32 ? UINT64_MAX : geo_subdivide_estimate(mesh, o.scheme, o.level);
    char f[32];
    s = geo_check_memory(subdivide_bytes(mesh, o.scheme, est), o.memory_limit,
                         "subdivide: level %u on %u faces would make %s %s", o.level, mesh->face_count,
                         geo_count_text(est, f, sizeof f),
                         o.scheme == GEO_SUBDIVISION_LOOP ? "triangles" : "quads");
    if (s)
        return s;
    if (est > limit)
        return geo_fail(GEO_ERR_LIMIT, "subdivide: level %u gives %s%llu faces (limit %llu); use a lower level",
                        o.level, est == UINT64_MAX ? "more than " : "",
                        (unsigned long long)(est == UINT64_MAX ? UINT64_MAX : est), (unsigned long long)limit);
    bool use_osd = o.backend == GEO_SUBDIVISION_OPENSUBDIV ||
                   (o.backend == GEO_SUBDIVISION_AUTO && geo_opensubdiv_available());
    if (o.backend == GEO_SUBDIVISION_OPENSUBDIV && !geo_opensubdiv_available())
        return geo_opensubdiv_refine(0, 0, false, 0, NULL, 0, NULL, NULL, NULL, &(geo_subdivision_result){0});

    /* Topology on positions: vertex_origin merges vertices split for UV seams. */
    geo_mesh *tri = NULL;
    const geo_mesh *src = mesh;
    if (o.scheme == GEO_SUBDIVISION_LOOP && !geo_mesh_is_triangles(mesh)) {
        s = geo_mesh_copy(mesh, &tri);
        if (!s)
            s = geo_mesh_triangulate_fan(tri);
        if (s) {
            geo_mesh_destroy(tri);
            return s;
        }
        src = tri;
    }
    level_mesh lm;
    memset(&lm, 0, sizeof lm);
    uint32_t nc = src->face_offsets[src->face_count];
    uint32_t npos = src->vertex_count;
    uint32_t *posid = malloc((size_t)src->vertex_count * 4 + 4);
    if (!posid)
        s = geo_fail_oom();
    if (!s) {
        if (src->vertex_origin) {
            npos = 0;
            for (uint32_t v = 0; v < src->vertex_count; v++)
                npos = src->vertex_origin[v] + 1 > npos ? src->vertex_origin[v] + 1 : npos;
            for (uint32_t v = 0; v < src->vertex_count; v++)
                posid[v] = src->vertex_origin[v];
        } else {
            for (uint32_t v = 0; v < src->vertex_count; v++)
                posid[v] = v;
        }
        s = alloc_level(&lm, npos, src->face_count, nc, src->uvs != NULL);
    }
    if (!s) {
        memset(lm.p, 0, (size_t)npos * 3 * sizeof(double));
        for (uint32_t v = 0; v < src->vertex_count; v++)
            for (int d = 0; d < 3; d++)
                lm.p[(size_t)posid[v] * 3 + d] = src->positions[(size_t)v * 3 + d];
        memcpy(lm.off, src->face_offsets, ((size_t)src->face_count + 1) * 4);
        for (uint32_t c = 0; c < nc; c++) {
            uint32_t v = src->indices[c];
            lm.idx[c] = posid[v];
            if (lm.uv) {
                lm.uv[(size_t)c * 2] = src->uvs[(size_t)v * 2];
                lm.uv[(size_t)c * 2 + 1] = src->uvs[(size_t)v * 2 + 1];
            }
        }
    }
    free(posid);
    geo_subdivision_result res;
    memset(&res, 0, sizeof res);
    double t0 = geo_cpu_seconds();
    if (!s && use_osd) {
        float *pf = malloc((size_t)npos * 12 + 4), *uvf = lm.uv ? malloc((size_t)nc * 8 + 4) : NULL;
        if (!pf || (lm.uv && !uvf))
            s = geo_fail_oom();
        for (size_t i = 0; !s && i < (size_t)npos * 3; i++)
            pf[i] = (float)lm.p[i];
        for (size_t i = 0; !s && uvf && i < (size_t)nc * 2; i++)
            uvf[i] = (float)lm.uv[i];
        if (!s)
            s = geo_opensubdiv_refine(o.scheme == GEO_SUBDIVISION_LOOP, o.level, o.limit, npos, pf, lm.nf, lm.off,
                                      lm.idx, uvf, &res);
        free(pf);
        free(uvf);
    } else if (!s) {
        s = builtin_refine(o.scheme == GEO_SUBDIVISION_LOOP, o.level, o.limit, &lm, &res);
    }
    double t1 = geo_cpu_seconds();
    level_free(&lm);
    geo_mesh_destroy(tri);
    if (!s)
        s = build_mesh(&res, mesh->allocator, out);
    geo_subdivision_result_free(&res);
    if (!s && o.limit && !(*out)->normals) {
        geo_normal_options no = geo_normal_options_default();
        no.weight = GEO_NORMAL_WEIGHT_ANGLE;
        s = geo_mesh_compute_normals(*out, &no);
        if (s) {
            geo_mesh_destroy(*out);
            *out = NULL;
        }
    }
    if (!s)
        s = check_finite(mesh, *out);
    if (s) {
        geo_mesh_destroy(*out);
        *out = NULL;
        return s;
    }
    if (stats) {
        stats->vertices = (*out)->vertex_count;
        stats->faces = (*out)->face_count;
        stats->estimated_faces = est;
        stats->backend = use_osd ? "opensubdiv" : "builtin";
        stats->seconds = t1 - t0;
    }
    return GEO_OK;
}
