/* Surface distances between meshes (Metro-style) over an AABB tree. */
#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "geo/compare.h"
#include "geo/vecmath.h"
#include "internal/alloc.h"
#include "internal/closest_point.h"
#include "internal/error.h"
#include "internal/thread_pool.h"

geo_compare_options geo_compare_options_default(void)
{
    geo_compare_options o;
    memset(&o, 0, sizeof o);
    return o;
}

/* ---- AABB tree --------------------------------------------------------- */

typedef struct bvh_node {
    float lo[3], hi[3];
    uint32_t first; /* leaf: first triangle; inner: left child (right = left + 1) */
    uint32_t count; /* triangles in a leaf, 0 for inner nodes */
} bvh_node;

struct geo_mesh_bvh {
    uint32_t tri_count, node_count;
    float *tri;        /* 9 floats per triangle, in tree order */
    uint32_t *tri_id;  /* tree order -> triangle index */
    bvh_node *nodes;
    uint32_t node_capacity;
    const geo_allocator *allocator; /* the mesh's, for every array here */
};

#define LEAF_SIZE 4

typedef struct build_item {
    float centroid[3];
    uint32_t id;
} build_item;

/* Spreads the low 10 bits of x to every third bit. */
static uint32_t spread3(uint32_t x)
{
    x &= 0x3ff;
    x = (x | (x << 16)) & 0x030000ff;
    x = (x | (x << 8)) & 0x0300f00f;
    x = (x | (x << 4)) & 0x030c30c3;
    x = (x | (x << 2)) & 0x09249249;
    return x;
}

/* Orders items along a Morton curve of their centroids (30-bit codes, LSD
 * radix sort, ties in input order): halving a run of this order splits
 * space about as well as a median split, in linear time. */
static bool morton_order(const geo_allocator *al, build_item *items, uint32_t n)
{
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++) {
            float c = items[i].centroid[k];
            lo[k] = c < lo[k] ? c : lo[k];
            hi[k] = c > hi[k] ? c : hi[k];
        }
    uint32_t *code = geo_alloc(al, (size_t)n * 2 * sizeof *code);
    build_item *tmp = geo_alloc(al, (size_t)n * sizeof *tmp);
    if (!code || !tmp) {
        geo_free(al, code, (size_t)n * 2 * sizeof *code);
        geo_free(al, tmp, (size_t)n * sizeof *tmp);
        return false;
    }
    for (uint32_t i = 0; i < n; i++) {
        uint32_t q[3];
        for (int k = 0; k < 3; k++) {
            float ext = hi[k] - lo[k];
            float f = ext > 0 ? (items[i].centroid[k] - lo[k]) / ext * 1023.0f : 0.0f;
            q[k] = f >= 0 ? (uint32_t)f : 0;
        }
        code[i] = spread3(q[0]) << 2 | spread3(q[1]) << 1 | spread3(q[2]);
    }
    uint32_t *code_tmp = code + n;
    build_item *from = items, *to = tmp;
    uint32_t *cfrom = code, *cto = code_tmp;
    for (int shift = 0; shift < 30; shift += 10) {
        uint32_t count[1025] = {0};
        for (uint32_t i = 0; i < n; i++)
            count[((cfrom[i] >> shift) & 1023) + 1]++;
        for (int i = 0; i < 1024; i++)
            count[i + 1] += count[i];
        for (uint32_t i = 0; i < n; i++) {
            uint32_t d = count[(cfrom[i] >> shift) & 1023]++;
            to[d] = from[i];
            cto[d] = cfrom[i];
        }
        build_item *t = from;
        from = to;
        to = t;
        uint32_t *ct = cfrom;
        cfrom = cto;
        cto = ct;
    }
    if (from != items)
        memcpy(items, from, (size_t)n * sizeof *items);
    geo_free(al, code, (size_t)n * 2 * sizeof *code);
    geo_free(al, tmp, (size_t)n * sizeof *tmp);
    return true;
}

geo_status geo_mesh_bvh_create(const geo_mesh *m, geo_mesh_bvh **out)
{
    *out = NULL;
    uint64_t nt64 = geo_mesh_triangle_count(m);
    if (nt64 == 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "compare: the mesh has no faces");
    if (nt64 > UINT32_MAX / 9)
        return geo_fail(GEO_ERR_LIMIT, "compare: too many triangles");
    uint32_t nt = (uint32_t)nt64;
    const geo_allocator *al = m->allocator;
    const size_t tri_bytes = (size_t)nt * 9 * sizeof(float), items_bytes = (size_t)nt * sizeof(build_item);
    const size_t stack_bytes = sizeof(uint32_t[3]) * 128;
    /* A median-split tree over n leaves of <= LEAF_SIZE has < 2n/LEAF_SIZE*2 nodes. */
    uint32_t max_nodes = 2 * nt + 1;
    const size_t nodes_bytes = (size_t)max_nodes * sizeof(bvh_node);
    geo_mesh_bvh *b = geo_alloc(al, sizeof *b);
    if (b)
        memset(b, 0, sizeof *b);
    float *tri = geo_alloc(al, tri_bytes);
    build_item *items = geo_alloc(al, items_bytes);
    bvh_node *nodes = geo_alloc(al, nodes_bytes);
    uint32_t (*stack)[3] = geo_alloc(al, stack_bytes);
#define FREE_SCRATCH()                                                                                       \
    (geo_free(al, tri, tri_bytes), geo_free(al, items, items_bytes), geo_free(al, stack, stack_bytes))
    if (!b || !tri || !items || !nodes || !stack) {
        FREE_SCRATCH();
        geo_free(al, nodes, nodes_bytes);
        geo_free(al, b, sizeof *b);
        return geo_fail_oom();
    }
    uint32_t t = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        for (uint32_t i = 1; i + 1 < geo_mesh_face_size(m, f); i++, t++) {
            uint32_t v[3] = {c[0], c[i], c[i + 1]};
            for (int j = 0; j < 3; j++)
                memcpy(tri + (size_t)t * 9 + j * 3, m->positions + (size_t)v[j] * 3, 12);
            items[t].id = t;
            for (int k = 0; k < 3; k++)
                items[t].centroid[k] =
                    (tri[(size_t)t * 9 + k] + tri[(size_t)t * 9 + 3 + k] + tri[(size_t)t * 9 + 6 + k]) / 3;
        }
    }
    if (!morton_order(al, items, nt)) {
        FREE_SCRATCH();
        geo_free(al, nodes, nodes_bytes);
        geo_free(al, b, sizeof *b);
        return geo_fail_oom();
    }
    /* Iterative build: (node, first item, count); every child gets a higher
     * index than its parent, so one backward sweep fills in the bounds. */
    uint32_t node_count = 1, top = 0;
    stack[top][0] = 0, stack[top][1] = 0, stack[top][2] = nt, top++;
    while (top) {
        top--;
        uint32_t node = stack[top][0], first = stack[top][1], count = stack[top][2];
        bvh_node *nd = &nodes[node];
        if (count <= LEAF_SIZE) {
            nd->first = first;
            nd->count = count;
            continue;
        }
        uint32_t half = count / 2;
        nd->first = node_count;
        nd->count = 0;
        node_count += 2;
        /* The stack holds at most one pending sibling per level: depth ~ log2(n). */
        stack[top][0] = nd->first, stack[top][1] = first, stack[top][2] = half, top++;
        stack[top][0] = nd->first + 1, stack[top][1] = first + half, stack[top][2] = count - half, top++;
    }
    for (uint32_t i = node_count; i-- > 0;) {
        bvh_node *nd = &nodes[i];
        for (int k = 0; k < 3; k++) {
            nd->lo[k] = INFINITY;
            nd->hi[k] = -INFINITY;
        }
        if (nd->count) {
            for (uint32_t j = nd->first; j < nd->first + nd->count; j++) {
                const float *t = tri + (size_t)items[j].id * 9;
                for (int v = 0; v < 9; v++) {
                    float x = t[v];
                    nd->lo[v % 3] = x < nd->lo[v % 3] ? x : nd->lo[v % 3];
                    nd->hi[v % 3] = x > nd->hi[v % 3] ? x : nd->hi[v % 3];
                }
            }
        } else {
            const bvh_node *l = &nodes[nd->first], *r = &nodes[nd->first + 1];
            for (int k = 0; k < 3; k++) {
                nd->lo[k] = l->lo[k] < r->lo[k] ? l->lo[k] : r->lo[k];
                nd->hi[k] = l->hi[k] > r->hi[k] ? l->hi[k] : r->hi[k];
            }
        }
    }
    /* Triangles in tree order, for locality in queries. */
    b->tri = geo_alloc(al, tri_bytes);
    b->tri_id = geo_alloc(al, (size_t)nt * sizeof *b->tri_id);
    if (!b->tri || !b->tri_id) {
        FREE_SCRATCH();
        geo_free(al, nodes, nodes_bytes);
        geo_free(al, b->tri, tri_bytes);
        geo_free(al, b->tri_id, (size_t)nt * sizeof *b->tri_id);
        geo_free(al, b, sizeof *b);
        return geo_fail_oom();
    }
    for (uint32_t i = 0; i < nt; i++) {
        memcpy(b->tri + (size_t)i * 9, tri + (size_t)items[i].id * 9, 36);
        b->tri_id[i] = items[i].id;
    }
    FREE_SCRATCH();
#undef FREE_SCRATCH
    b->allocator = al;
    b->node_capacity = max_nodes;
    b->nodes = nodes;
    b->node_count = node_count;
    b->tri_count = nt;
    *out = b;
    return GEO_OK;
}

void geo_mesh_bvh_destroy(geo_mesh_bvh *b)
{
    if (!b)
        return;
    const geo_allocator *al = b->allocator;
    geo_free(al, b->tri, (size_t)b->tri_count * 9 * sizeof *b->tri);
    geo_free(al, b->tri_id, (size_t)b->tri_count * sizeof *b->tri_id);
    geo_free(al, b->nodes, (size_t)b->node_capacity * sizeof *b->nodes);
    geo_free(al, b, sizeof *b);
}

static double box_distance2(const bvh_node *n, const double p[3])
{
    double d2 = 0;
    for (int k = 0; k < 3; k++) {
        double d = p[k] < n->lo[k] ? n->lo[k] - p[k] : (p[k] > n->hi[k] ? p[k] - n->hi[k] : 0);
        d2 += d * d;
    }
    return d2;
}

/* Squared distance to the nearest triangle; *slot is its position in tree order. */
static double nearest2(const geo_mesh_bvh *b, const float pf[3], uint32_t *slot, double bq[3])
{
    double p[3] = {pf[0], pf[1], pf[2]}, best = INFINITY;
    uint32_t best_tri = 0;
    uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top) {
        const bvh_node *n = &b->nodes[stack[--top]];
        if (box_distance2(n, p) >= best)
            continue;
        if (n->count) {
            for (uint32_t i = n->first; i < n->first + n->count; i++) {
                double q[3];
                const float *t = b->tri + (size_t)i * 9;
                double d2 = geo_closest_point_triangle(p, t, t + 3, t + 6, q);
                if (d2 < best) {
                    best = d2;
                    best_tri = i;
                    memcpy(bq, q, sizeof q);
                }
            }
            continue;
        }
        const bvh_node *l = &b->nodes[n->first], *r = &b->nodes[n->first + 1];
        double dl = box_distance2(l, p), dr = box_distance2(r, p);
        /* Nearer child last, so it is popped first. */
        if (top + 2 > 128)
            top = 0; /* cannot happen for a median tree of < 2^60 triangles */
        if (dl < dr) {
            if (dr < best)
                stack[top++] = n->first + 1;
            if (dl < best)
                stack[top++] = n->first;
        } else {
            if (dl < best)
                stack[top++] = n->first;
            if (dr < best)
                stack[top++] = n->first + 1;
        }
    }
    *slot = best_tri;
    return best;
}

double geo_mesh_bvh_nearest(const geo_mesh_bvh *b, const float p[3], uint32_t *triangle, float closest[3])
{
    uint32_t slot;
    double q[3] = {0, 0, 0};
    double d2 = nearest2(b, p, &slot, q);
    if (triangle)
        *triangle = b->tri_id[slot];
    if (closest)
        for (int k = 0; k < 3; k++)
            closest[k] = (float)q[k];
    return sqrt(d2);
}

/* ---- sampling ---------------------------------------------------------- */

static uint64_t splitmix(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static double uniform01(uint64_t *state)
{
    return (splitmix(state) >> 11) * (1.0 / 9007199254740992.0);
}

typedef struct one_sided {
    double max, sum, sum2;
    uint64_t count;
} one_sided;

/* The queries run in parallel, everything else serially and in the serial
 * order: the points are made (one RNG stream, the carry of the systematic
 * sampling) into a window, the window's distances are found piece by piece
 * on the pool, and the sums then run over the window in sample order. So the
 * figures have the bits of a one-thread run for any thread count, and the
 * pieces (QUERY_PIECE points of a QUERY_WINDOW window) are fixed by the
 * input alone. The serial part is a few ns per point against a tree query
 * of a microsecond or more. */
#define QUERY_WINDOW 65536u
#define QUERY_PIECE 1024u

typedef struct query_job {
    const geo_mesh_bvh *to;
    const float *points; /* xyz */
    uint32_t count;
    double *distance;
} query_job;

static geo_status query_piece(void *ctx, uint64_t piece)
{
    const query_job *q = ctx;
    uint32_t first = (uint32_t)piece * QUERY_PIECE;
    uint32_t last = first + QUERY_PIECE < q->count ? first + QUERY_PIECE : q->count;
    for (uint32_t i = first; i < last; i++)
        q->distance[i] = geo_mesh_bvh_nearest(q->to, q->points + (size_t)i * 3, NULL, NULL);
    return GEO_OK;
}

static geo_status query_window(geo_thread_pool *pool, query_job *q)
{
    return geo_thread_pool_run(pool, (q->count + QUERY_PIECE - 1) / QUERY_PIECE, query_piece, q);
}

typedef struct sample_scratch {
    float *points;
    double *distance;
} sample_scratch;

/* Sums a window of surface samples in order, as the serial loop did. */
static geo_status flush_samples(geo_thread_pool *pool, const geo_mesh_bvh *to, sample_scratch *w, uint32_t n,
                                one_sided *r)
{
    query_job q = {to, w->points, n, w->distance};
    geo_status s = query_window(pool, &q);
    if (s)
        return s;
    for (uint32_t i = 0; i < n; i++) {
        double d = w->distance[i];
        r->max = fmax(r->max, d);
        r->sum += d;
        r->sum2 += d * d;
        r->count++;
    }
    return GEO_OK;
}

/* Distances from samples of `from` (its vertices, then `samples` points
 * spread over its area) to the surface in `to`. */
static geo_status sample_distances(geo_thread_pool *pool, const geo_mesh *from, const geo_mesh_bvh *to,
                                   uint32_t samples, uint64_t seed, sample_scratch *w, one_sided *r)
{
    memset(r, 0, sizeof *r);
    geo_status s;
    for (uint32_t v0 = 0; v0 < from->vertex_count; v0 += QUERY_WINDOW) {
        uint32_t n = from->vertex_count - v0 < QUERY_WINDOW ? from->vertex_count - v0 : QUERY_WINDOW;
        query_job q = {to, from->positions + (size_t)v0 * 3, n, w->distance};
        if ((s = query_window(pool, &q)) != GEO_OK)
            return s;
        for (uint32_t i = 0; i < n; i++)
            r->max = fmax(r->max, w->distance[i]);
    }
    double total = geo_mesh_area(from);
    if (!(total > 0))
        return GEO_OK;
    uint64_t rng = seed ^ 0x5eedu;
    double carry = 0; /* systematic sampling: each triangle gets its share of the count */
    uint32_t filled = 0;
    for (uint32_t f = 0; f < from->face_count; f++) {
        const uint32_t *c = geo_mesh_face(from, f);
        for (uint32_t i = 1; i + 1 < geo_mesh_face_size(from, f); i++) {
            const float *a = from->positions + (size_t)c[0] * 3, *b = from->positions + (size_t)c[i] * 3,
                        *cc = from->positions + (size_t)c[i + 1] * 3;
            double e1[3], e2[3];
            for (int k = 0; k < 3; k++) {
                e1[k] = (double)b[k] - a[k];
                e2[k] = (double)cc[k] - a[k];
            }
            double normal[3];
            geo_d3_cross(e1, e2, normal);
            double share = samples * 0.5 * geo_d3_length(normal) / total + carry;
            uint32_t n = (uint32_t)share;
            carry = share - n;
            for (uint32_t k0 = 0; k0 < n; k0++) {
                double r1 = sqrt(uniform01(&rng)), r2 = uniform01(&rng);
                float *p = w->points + (size_t)filled * 3;
                for (int k = 0; k < 3; k++)
                    p[k] = (float)((1 - r1) * a[k] + r1 * (1 - r2) * b[k] + r1 * r2 * cc[k]);
                if (++filled == QUERY_WINDOW) {
                    if ((s = flush_samples(pool, to, w, filled, r)) != GEO_OK)
                        return s;
                    filled = 0;
                }
            }
        }
    }
    return flush_samples(pool, to, w, filled, r);
}

/* Faces of B facing against the nearest face of A, counted per piece of
 * FLIP_PIECE triangles (an integer sum: any order gives the same count). */
#define FLIP_PIECE 1024u

typedef struct flip_job {
    const geo_mesh_bvh *ta, *tb;
    uint32_t *piece_flips;
} flip_job;

static void triangle_normal(const float *t, double n[3])
{
    double e1[3] = {(double)t[3] - t[0], (double)t[4] - t[1], (double)t[5] - t[2]};
    double e2[3] = {(double)t[6] - t[0], (double)t[7] - t[1], (double)t[8] - t[2]};
    geo_d3_cross(e1, e2, n);
}

/* Flips: each triangle of B against the triangle of A nearest its centroid. */
static geo_status flip_piece(void *ctx, uint64_t piece)
{
    const flip_job *j = ctx;
    const geo_mesh_bvh *ta = j->ta, *tb = j->tb;
    uint32_t first = (uint32_t)piece * FLIP_PIECE;
    uint32_t last = first + FLIP_PIECE < tb->tri_count ? first + FLIP_PIECE : tb->tri_count;
    uint32_t flips = 0;
    for (uint32_t i = first; i < last; i++) {
        const float *t = tb->tri + (size_t)i * 9;
        float centroid[3];
        for (int k = 0; k < 3; k++)
            centroid[k] = (t[k] + t[3 + k] + t[6 + k]) / 3;
        uint32_t slot;
        double q[3];
        nearest2(ta, centroid, &slot, q);
        double nb[3], na[3];
        triangle_normal(t, nb);
        triangle_normal(ta->tri + (size_t)slot * 9, na);
        if (geo_d3_dot(na, nb) < 0)
            flips++;
    }
    j->piece_flips[piece] = flips;
    return GEO_OK;
}

geo_status geo_mesh_compare(const geo_mesh *a, const geo_mesh *b, const geo_compare_options *options,
                            geo_compare_stats *out)
{
    double t0 = geo_wall_seconds();
    geo_compare_options o = options ? *options : geo_compare_options_default();
    uint32_t samples = o.samples ? o.samples : 1000000;
    memset(out, 0, sizeof *out);
    geo_status s = geo_mesh_check(a);
    if (!s)
        s = geo_mesh_check(b);
    if (s)
        return s;
    geo_mesh_bvh *ta, *tb;
    s = geo_mesh_bvh_create(a, &ta);
    if (s)
        return s;
    s = geo_mesh_bvh_create(b, &tb);
    if (s) {
        geo_mesh_bvh_destroy(ta);
        return s;
    }
    /* One pool for every parallel step of the call. */
    const geo_allocator *al = a->allocator;
    geo_thread_pool *pool = NULL;
    sample_scratch w = {geo_alloc_array(al, (uint64_t)QUERY_WINDOW * 3, sizeof(float)),
                        geo_alloc_array(al, QUERY_WINDOW, sizeof(double))};
    uint64_t flip_pieces = (tb->tri_count + (uint64_t)FLIP_PIECE - 1) / FLIP_PIECE;
    uint32_t *piece_flips = geo_alloc_array(al, flip_pieces, sizeof *piece_flips);
    one_sided ab, ba;
    if (!w.points || !w.distance || !piece_flips)
        s = geo_fail_oom();
    if (!s)
        s = geo_thread_pool_create(o.threads, al, &pool);
    if (!s)
        s = sample_distances(pool, a, tb, samples, o.seed, &w, &ab);
    if (!s)
        s = sample_distances(pool, b, ta, samples, o.seed + 1, &w, &ba);
    flip_job fj = {ta, tb, piece_flips};
    if (!s)
        s = geo_thread_pool_run(pool, flip_pieces, flip_piece, &fj);
    geo_thread_pool_destroy(pool);
    geo_free_array(al, w.points, (uint64_t)QUERY_WINDOW * 3, sizeof(float));
    geo_free_array(al, w.distance, QUERY_WINDOW, sizeof(double));
    if (s) {
        geo_free_array(al, piece_flips, flip_pieces, sizeof *piece_flips);
        geo_mesh_bvh_destroy(ta);
        geo_mesh_bvh_destroy(tb);
        return s;
    }
    for (uint64_t i = 0; i < flip_pieces; i++)
        out->flips += piece_flips[i];
    geo_free_array(al, piece_flips, flip_pieces, sizeof *piece_flips);
    out->hausdorff_a_to_b = ab.max;
    out->hausdorff_b_to_a = ba.max;
    out->hausdorff = fmax(ab.max, ba.max);
    double ma = ab.count ? ab.sum / ab.count : 0, mb = ba.count ? ba.sum / ba.count : 0;
    double qa = ab.count ? ab.sum2 / ab.count : 0, qb = ba.count ? ba.sum2 / ba.count : 0;
    out->mean = 0.5 * (ma + mb);
    out->rms = sqrt(0.5 * (qa + qb));
    out->samples_a = (uint32_t)ab.count;
    out->samples_b = (uint32_t)ba.count;
    out->diag = geo_mesh_diagonal(a);
    if (out->diag > 0) {
        out->hausdorff_rel = out->hausdorff / out->diag;
        out->mean_rel = out->mean / out->diag;
        out->rms_rel = out->rms / out->diag;
    }
    geo_mesh_bvh_destroy(ta);
    geo_mesh_bvh_destroy(tb);
    /* A mesh validate rejects is simply not manifold; running out of memory
     * while checking is a failure of the call, not a "no". */
    geo_mesh_report ra, rb;
    if ((s = geo_mesh_validate(a, &ra)) == GEO_OK)
        out->manifold_a = ra.manifold;
    else if (s == GEO_ERR_OUT_OF_MEMORY)
        return s;
    if ((s = geo_mesh_validate(b, &rb)) == GEO_OK)
        out->manifold_b = rb.manifold;
    else if (s == GEO_ERR_OUT_OF_MEMORY)
        return s;
    out->seconds = geo_wall_seconds() - t0;
    return GEO_OK;
}
