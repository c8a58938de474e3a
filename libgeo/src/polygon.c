/* Polygons: planes, side tests, intersections, splitting and triangulation
 * (book §4.7–4.11, §4.13). See geo/polygon.h. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geo/polygon.h"
#include "geo/vecmath.h"
#include "internal/alloc.h"
#include "internal/enum_names.h"
#include "internal/error.h"
#include "internal/float_text.h"
#ifdef GEO_HAVE_CGAL
#include "geo/cgal.h"
#endif

/* ---- planes and side tests --------------------------------------------- */

geo_status geo_plane_from_polygon(const float *positions, const uint32_t *index, uint32_t count,
                                  geo_plane *out)
{
    memset(out, 0, sizeof *out);
    if (count < 3)
        return geo_fail(GEO_ERR_INVALID_DATA, "polygon has %u corners (need at least 3)", count);
    double n[3] = {0, 0, 0}, c[3] = {0, 0, 0};
    for (uint32_t i = 0; i < count; i++) {
        const float *p = positions + 3 * (size_t)(index ? index[i] : i);
        const float *q = positions + 3 * (size_t)(index ? index[(i + 1) % count] : (i + 1) % count);
        /* Newell: each edge contributes the area of its projection on the
         * three coordinate planes. */
        n[0] += ((double)p[1] - q[1]) * ((double)p[2] + q[2]);
        n[1] += ((double)p[2] - q[2]) * ((double)p[0] + q[0]);
        n[2] += ((double)p[0] - q[0]) * ((double)p[1] + q[1]);
        for (int k = 0; k < 3; k++)
            c[k] += p[k];
    }
    double len = geo_d3_length(n);
    if (!(len > 0) || !isfinite(len))
        return geo_fail(GEO_ERR_INVALID_DATA, "polygon has no area");
    for (int k = 0; k < 3; k++) {
        out->n[k] = n[k] / len;
        c[k] /= count;
    }
    out->d = -geo_d3_dot(out->n, c);
    return GEO_OK;
}

geo_status geo_plane_from_points(const double a[3], const double b[3], const double c[3], geo_plane *out)
{
    double u[3], v[3], n[3];
    geo_d3_sub(b, a, u);
    geo_d3_sub(c, a, v);
    geo_d3_cross(u, v, n);
    double len = geo_d3_length(n);
    memset(out, 0, sizeof *out);
    if (!(len > 0) || !isfinite(len))
        return geo_fail(GEO_ERR_INVALID_DATA, "points are collinear");
    for (int k = 0; k < 3; k++)
        out->n[k] = n[k] / len;
    out->d = -geo_d3_dot(out->n, a);
    return GEO_OK;
}

geo_side geo_plane_classify_point(const geo_plane *plane, const double p[3], double epsilon)
{
    double s = geo_plane_distance(plane, p);
    if (s > epsilon)
        return GEO_SIDE_FRONT;
    if (s < -epsilon)
        return GEO_SIDE_BACK;
    return GEO_SIDE_ON;
}

geo_status geo_orient3d_exact(const double a[3], const double b[3], const double c[3], const double d[3],
                              geo_side *out)
{
#ifdef GEO_HAVE_CGAL
    int s = geo_cgal_orient3d(a, b, c, d);
    *out = s > 0 ? GEO_SIDE_FRONT : s < 0 ? GEO_SIDE_BACK : GEO_SIDE_ON;
    return GEO_OK;
#else
    (void)a; (void)b; (void)c; (void)d;
    *out = GEO_SIDE_ON;
    return geo_fail(GEO_ERR_UNSUPPORTED, "exact predicates need CGAL (built with GEO_WITH_CGAL=OFF)");
#endif
}

geo_status geo_orient2d_exact(const double a[2], const double b[2], const double c[2], geo_side *out)
{
#ifdef GEO_HAVE_CGAL
    int s = geo_cgal_orient2d(a, b, c);
    *out = s > 0 ? GEO_SIDE_FRONT : s < 0 ? GEO_SIDE_BACK : GEO_SIDE_ON;
    return GEO_OK;
#else
    (void)a; (void)b; (void)c;
    *out = GEO_SIDE_ON;
    return geo_fail(GEO_ERR_UNSUPPORTED, "exact predicates need CGAL (built with GEO_WITH_CGAL=OFF)");
#endif
}

bool geo_segment_plane_intersect(const double a[3], const double b[3], const geo_plane *plane, double *mu,
                                 double point[3])
{
    double ab[3];
    geo_d3_sub(b, a, ab);
    double denom = geo_d3_dot(plane->n, ab);
    if (denom == 0.0)
        return false;
    /* §4.8: mu = (-D - n·a) / (n·ab) */
    double m = (-plane->d - geo_d3_dot(plane->n, a)) / denom;
    if (!(m >= 0.0 && m <= 1.0))
        return false;
    if (mu)
        *mu = m;
    if (point)
        for (int k = 0; k < 3; k++)
            point[k] = a[k] + ab[k] * m;
    return true;
}

bool geo_ray_triangle_intersect(const double origin[3], const double dir[3], const double a[3],
                                const double b[3], const double c[3], double *t, double *u, double *v)
{
    /* §4.10: write the hit as a + mu1 ab + mu2 ac and solve for (t, mu1,
     * mu2) at once (Cramer's rule on the 3x3 system, Möller–Trumbore's
     * arrangement), which is the book's barycentric test without forming
     * the plane first. */
    double e1[3], e2[3], p[3];
    geo_d3_sub(b, a, e1);
    geo_d3_sub(c, a, e2);
    geo_d3_cross(dir, e2, p);
    double det = geo_d3_dot(e1, p);
    if (det == 0.0 || !isfinite(det))
        return false;
    double inv = 1.0 / det;
    double s[3], q[3];
    geo_d3_sub(origin, a, s);
    double mu1 = geo_d3_dot(s, p) * inv;
    if (mu1 < 0.0 || mu1 > 1.0)
        return false;
    geo_d3_cross(s, e1, q);
    double mu2 = geo_d3_dot(dir, q) * inv;
    if (mu2 < 0.0 || mu1 + mu2 > 1.0)
        return false;
    double tt = geo_d3_dot(e2, q) * inv;
    if (tt < 0.0)
        return false;
    if (t)
        *t = tt;
    if (u)
        *u = mu1;
    if (v)
        *v = mu2;
    return true;
}

int geo_line_sphere_intersect(const double origin[3], const double dir[3], const double center[3],
                              double radius, double mu[2])
{
    /* §4.11 without assuming |v| = 1: mu^2 (v·v) - 2 mu (a·v) + a·a - r^2 = 0
     * with a = c - p0. */
    double a[3];
    geo_d3_sub(center, origin, a);
    double vv = geo_d3_dot(dir, dir);
    if (!(vv > 0))
        return 0;
    double av = geo_d3_dot(a, dir);
    double aa = geo_d3_dot(a, a);
    double disc = av * av - vv * (aa - radius * radius);
    if (disc < 0)
        return 0;
    if (disc == 0) {
        mu[0] = mu[1] = av / vv;
        return 1;
    }
    double s = sqrt(disc);
    mu[0] = (av - s) / vv;
    mu[1] = (av + s) / vv;
    return 2;
}

/* ---- splitting a polygon ------------------------------------------------ */

static void poly_vertex_lerp(const geo_poly_vertex *a, const geo_poly_vertex *b, double t, geo_poly_vertex *out)
{
    float tf = (float)t;
    for (int k = 0; k < 3; k++)
        out->position[k] = a->position[k] + (b->position[k] - a->position[k]) * t;
    double len = 0;
    for (int k = 0; k < 3; k++) {
        out->normal[k] = a->normal[k] + (b->normal[k] - a->normal[k]) * tf;
        len += (double)out->normal[k] * out->normal[k];
    }
    if (len > 0) {
        float s = (float)(1.0 / sqrt(len));
        for (int k = 0; k < 3; k++)
            out->normal[k] *= s;
    }
    for (int k = 0; k < 2; k++)
        out->uv[k] = a->uv[k] + (b->uv[k] - a->uv[k]) * tf;
    for (int k = 0; k < 4; k++)
        out->color[k] = a->color[k] + (b->color[k] - a->color[k]) * tf;
}

static bool same_position(const geo_poly_vertex *a, const geo_poly_vertex *b)
{
    return a->position[0] == b->position[0] && a->position[1] == b->position[1] &&
           a->position[2] == b->position[2];
}

static void emit(geo_poly_vertex *out, uint32_t *count, const geo_poly_vertex *v)
{
    if (*count > 0 && same_position(&out[*count - 1], v))
        return;
    out[(*count)++] = *v;
}

static void finish_part(geo_poly_vertex *out, uint32_t *count)
{
    while (*count > 1 && same_position(&out[*count - 1], &out[0]))
        (*count)--;
    if (*count < 3)
        *count = 0;
}

static void newell_normal_d(const geo_poly_vertex *p, uint32_t n, double out[3])
{
    out[0] = out[1] = out[2] = 0;
    for (uint32_t i = 0; i < n; i++) {
        const double *a = p[i].position, *b = p[(i + 1) % n].position;
        out[0] += (a[1] - b[1]) * (a[2] + b[2]);
        out[1] += (a[2] - b[2]) * (a[0] + b[0]);
        out[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
}

/* The tolerance for corners of a polygon that is not in the plane: epsilon
 * is a distance measured within the polygon's own plane, from the line where
 * the two planes meet, so it shrinks with the sine of the angle between
 * them. A plane grazing a small polygon must not lump corners that are far
 * apart along the polygon into "on the plane" (that would make the front and
 * back parts overlap). */
static double inplane_epsilon(const double polygon_normal[3], const geo_plane *plane, double epsilon)
{
    const double *n = polygon_normal, *m = plane->n;
    double len = geo_d3_length(n);
    if (!(len > 0))
        return epsilon;
    double c[3];
    geo_d3_cross(n, m, c);
    double sine = geo_d3_length(c) / len;
    return epsilon * (sine < 1 ? sine : 1);
}

geo_split_result geo_polygon_split(const geo_poly_vertex *polygon, uint32_t count, const geo_plane *plane,
                                   double epsilon, const double *polygon_normal, geo_poly_vertex *front,
                                   uint32_t *front_count, geo_poly_vertex *back, uint32_t *back_count)
{
    *front_count = *back_count = 0;
    double n[3];
    if (polygon_normal)
        memcpy(n, polygon_normal, sizeof n);
    else
        newell_normal_d(polygon, count, n);
    bool coplanar = true;
    for (uint32_t i = 0; i < count && coplanar; i++)
        coplanar = fabs(geo_plane_distance(plane, polygon[i].position)) <= epsilon;
    if (coplanar) {
        bool facing = geo_d3_dot(n, plane->n) >= 0;
        geo_poly_vertex *dst = facing ? front : back;
        uint32_t *dst_count = facing ? front_count : back_count;
        for (uint32_t i = 0; i < count; i++)
            emit(dst, dst_count, &polygon[i]);
        finish_part(dst, dst_count);
        return facing ? GEO_SPLIT_COPLANAR_FRONT : GEO_SPLIT_COPLANAR_BACK;
    }
    double eps = inplane_epsilon(n, plane, epsilon);
    unsigned sides = 0;
    for (uint32_t i = 0; i < count; i++)
        sides |= (unsigned)geo_plane_classify_point(plane, polygon[i].position, eps);
    if (!(sides & GEO_SIDE_BACK)) {
        for (uint32_t i = 0; i < count; i++)
            emit(front, front_count, &polygon[i]);
        finish_part(front, front_count);
        return GEO_SPLIT_FRONT;
    }
    if (!(sides & GEO_SIDE_FRONT)) {
        for (uint32_t i = 0; i < count; i++)
            emit(back, back_count, &polygon[i]);
        finish_part(back, back_count);
        return GEO_SPLIT_BACK;
    }
    /* The book's walk (§4.9): previous := last; for each corner p, when the
     * segment previous→p changes side, its intersection goes to both
     * outputs; p then goes to its own side (both when it is on the plane). */
    uint32_t prev = count - 1;
    double prev_dist = geo_plane_distance(plane, polygon[prev].position);
    geo_side prev_side = geo_plane_classify_point(plane, polygon[prev].position, eps);
    for (uint32_t i = 0; i < count; i++) {
        const geo_poly_vertex *p = &polygon[i];
        double dist = geo_plane_distance(plane, p->position);
        geo_side side = geo_plane_classify_point(plane, p->position, eps);
        if ((prev_side == GEO_SIDE_FRONT && side == GEO_SIDE_BACK) ||
            (prev_side == GEO_SIDE_BACK && side == GEO_SIDE_FRONT)) {
            geo_poly_vertex s;
            double t = prev_dist / (prev_dist - dist);
            poly_vertex_lerp(&polygon[prev], p, t, &s);
            emit(front, front_count, &s);
            emit(back, back_count, &s);
        }
        if (side != GEO_SIDE_BACK)
            emit(front, front_count, p);
        if (side != GEO_SIDE_FRONT)
            emit(back, back_count, p);
        prev = i;
        prev_dist = dist;
        prev_side = side;
    }
    finish_part(front, front_count);
    finish_part(back, back_count);
    return GEO_SPLIT_SPANNING;
}

/* ---- ear clipping (earcut's algorithm) ---------------------------------- */

/* This follows earcut 3.2 (Mapbox, ISC licence) step for step, so that the
 * triangles match the reference implementation's on its own fixtures. */

static inline double min2(double a, double b)
{
    return a < b ? a : b;
}
static inline double max2(double a, double b)
{
    return a > b ? a : b;
}
static inline double min3(double a, double b, double c)
{
    return min2(a, min2(b, c));
}
static inline double max3(double a, double b, double c)
{
    return max2(a, max2(b, c));
}

typedef struct ec_node {
    double x, y;
    struct ec_node *prev, *next;
    uint32_t i;     /* index of the input point */
    int32_t z;      /* Morton code; during hole elimination, the owning bridge-index block */
    uint32_t zslot; /* entry in the z-order index (EC_NO_SLOT: none) */
    bool steiner;   /* a single-point hole: never filtered away */
    const struct ec_node *blocker; /* the point that last kept this corner from being an ear */
} ec_node;

#define EC_NO_SLOT UINT32_MAX

/* The z-order index of the ring being clipped: its points sorted by Morton
 * code in one array, where the reference keeps them in a second linked
 * list. A scan over an array has no chain of dependent loads, so it runs
 * much faster than the same walk over list links, and it can jump. A
 * clipped point stays in place, marked dead (coordinates NaN, so no box
 * test accepts it); the array is compacted, in order, when half of it is
 * dead. The points a scan can see are those the reference's walk sees. */
typedef struct ec_zentry {
    double x, y;
    int32_t z;
    uint32_t live;
    ec_node *node;
} ec_zentry;

/* The header pads the node array to a cache-line boundary. */
typedef struct ec_chunk {
    struct ec_chunk *next;
    size_t used, capacity;
    void *raw;         /* the allocation holding this chunk */
    size_t raw_bytes;  /* its size */
    char pad[64 - 2 * sizeof(void *) - 3 * sizeof(size_t)];
    ec_node nodes[];
} ec_chunk;

/* Bounding box of a run of at most EC_BLOCK consecutive ring edges: the
 * hole-bridge search skips whole blocks the leftward ray cannot reach. */
#define EC_BLOCK 16
typedef struct ec_block {
    double min_x, min_y, max_x, max_y;
    ec_node *head, *stop; /* first node, and the node just past the run */
} ec_block;

/* The union box of EC_GROUP consecutive blocks: a group the ray cannot
 * reach is skipped whole. The skip tests only get stricter as the search
 * goes on, so skipping a group skips exactly the blocks that would each have
 * been skipped, and the blocks are still visited in the same order. */
#define EC_GROUP 16
typedef struct ec_box {
    double min_x, min_y, max_x, max_y;
} ec_box;

/* Blocks whose box overlaps one horizontal strip of the outline's box: a
 * bridge ray at height y only meets blocks listed in y's strip. */
typedef struct ec_strip {
    uint32_t *blocks;
    uint32_t count, capacity;
} ec_strip;

typedef struct ec_candidate {
    double max_x;
    uint32_t index;
} ec_candidate;

typedef struct ec_ctx {
    ec_chunk *chunks;
    size_t chunk_size;
    uint32_t *tris;
    size_t tri_count, tri_capacity; /* in triangles */
    ec_node **stack;
    size_t stack_count, stack_capacity;
    ec_block *blocks;
    size_t block_count, block_capacity;
    ec_box *groups;
    size_t group_capacity;
    bool index_active;  /* blocks are live (during hole elimination) */
    bool filtered_out;  /* the last ec_filter removed something */
    ec_zentry *zindex, *zscratch;
    size_t zcount, zdead, zcapacity;
    bool z_exact; /* every code of the index is an exact 15-bit interleave */
    ec_candidate *cand; /* blocks a hole's bridge ray may reach */
    size_t cand_capacity;
    ec_strip *strips;
    uint32_t strip_count;
    uint32_t *stamps; /* per block: the query that last listed it */
    uint32_t stamp;
    double strip_min_y, strip_scale;
    double min_x, min_y, inv_size;
    bool failed; /* out of memory */
    const geo_allocator *allocator;
    /* allocated sizes of the arrays that grow in pairs (one may grow
     * without the other when memory runs out) */
    size_t zindex_bytes, zscratch_bytes, blocks_bytes, stamps_bytes;
} ec_ctx;

static ec_node *ec_alloc(ec_ctx *c, uint32_t i, double x, double y)
{
    ec_chunk *ch = c->chunks;
    if (!ch || ch->used == ch->capacity) {
        size_t cap = c->chunk_size;
        size_t bytes = (sizeof(ec_chunk) + cap * sizeof(ec_node) + 63) / 64 * 64;
        /* cache-line aligned; an allocator promises less, so it gets the slack */
        size_t raw_bytes = c->allocator ? bytes + 63 : bytes;
        void *raw = c->allocator ? geo_alloc(c->allocator, raw_bytes) : aligned_alloc(64, bytes);
        if (!raw) {
            c->failed = true;
            return NULL;
        }
        ec_chunk *n = (ec_chunk *)(((uintptr_t)raw + 63) & ~(uintptr_t)63);
        n->raw = raw;
        n->raw_bytes = raw_bytes;
        n->next = ch;
        n->used = 0;
        n->capacity = cap;
        c->chunks = ch = n;
    }
    ec_node *p = &ch->nodes[ch->used++];
    p->x = x;
    p->y = y;
    p->i = i;
    p->z = 0;
    p->zslot = EC_NO_SLOT;
    p->blocker = NULL;
    p->prev = p->next = NULL;
    p->steiner = false;
    return p;
}

static void ec_free(ec_ctx *c)
{
    const geo_allocator *a = c->allocator;
    while (c->chunks) {
        ec_chunk *n = c->chunks->next;
        geo_free(a, c->chunks->raw, c->chunks->raw_bytes);
        c->chunks = n;
    }
    geo_free(a, c->stack, c->stack_capacity * sizeof *c->stack);
    geo_free(a, c->blocks, c->blocks_bytes);
    geo_free(a, c->groups, c->group_capacity * sizeof *c->groups);
    geo_free(a, c->zscratch, c->zscratch_bytes);
    geo_free(a, c->zindex, c->zindex_bytes);
    geo_free(a, c->cand, c->cand_capacity * sizeof *c->cand);
    for (uint32_t s = 0; s < c->strip_count; s++)
        geo_free(a, c->strips[s].blocks, (size_t)c->strips[s].capacity * sizeof *c->strips[s].blocks);
    geo_free(a, c->strips, (size_t)c->strip_count * sizeof *c->strips);
    geo_free(a, c->stamps, c->stamps_bytes);
}

static uint32_t ec_strip_of(const ec_ctx *c, double y)
{
    double t = (y - c->strip_min_y) * c->strip_scale;
    if (!(t >= 0))
        return 0;
    if (t >= (double)(c->strip_count - 1))
        return c->strip_count - 1;
    return (uint32_t)t;
}

/* Lists block `index` in strips first..last. */
static void ec_strips_add(ec_ctx *c, uint32_t index, uint32_t first, uint32_t last)
{
    for (uint32_t s = first; s <= last && s < c->strip_count; s++) {
        ec_strip *st = &c->strips[s];
        if (st->count == st->capacity) {
            uint32_t cap = st->capacity ? st->capacity * 2 : 16;
            uint32_t *v = geo_realloc(c->allocator, st->blocks, (size_t)st->capacity * sizeof *v, (size_t)cap * sizeof *v);
            if (!v) {
                c->failed = true;
                return;
            }
            st->blocks = v;
            st->capacity = cap;
        }
        st->blocks[st->count++] = index;
    }
}

static void ec_emit(ec_ctx *c, const ec_node *a, const ec_node *b, const ec_node *d)
{
    if (c->tri_count == c->tri_capacity) {
        size_t cap = c->tri_capacity ? c->tri_capacity * 2 : 64;
        uint32_t *t = geo_realloc(c->allocator, c->tris, c->tri_capacity * 3 * sizeof(uint32_t),
                                  geo_array_bytes(cap, 3 * sizeof(uint32_t)));
        if (!t) {
            c->failed = true;
            return;
        }
        c->tris = t;
        c->tri_capacity = cap;
    }
    uint32_t *t = c->tris + 3 * c->tri_count++;
    t[0] = a->i;
    t[1] = b->i;
    t[2] = d->i;
}

/* Twice the signed area of triangle p, q, r in earcut's sign convention:
 * negative when p, q, r turn counter-clockwise with y up. */
static inline double ec_area(const ec_node *p, const ec_node *q, const ec_node *r)
{
    return (q->y - p->y) * (r->x - q->x) - (q->x - p->x) * (r->y - q->y);
}

static inline bool ec_equals(const ec_node *a, const ec_node *b)
{
    return a->x == b->x && a->y == b->y;
}

static ec_node *ec_insert(ec_ctx *c, uint32_t i, double x, double y, ec_node *last)
{
    ec_node *p = ec_alloc(c, i, x, y);
    if (!p)
        return NULL;
    if (!last) {
        p->prev = p->next = p;
    } else {
        p->next = last->next;
        p->prev = last;
        last->next->prev = p;
        last->next = p;
    }
    return p;
}

/* Grows head's block to cover tail, so an edge healed by removing the node
 * between them cannot escape the index. */
static void ec_grow_block(ec_ctx *c, const ec_node *head, const ec_node *tail)
{
    if (head->z < 0 || (size_t)head->z >= c->block_count)
        return;
    ec_block *b = &c->blocks[head->z];
    uint32_t s0 = ec_strip_of(c, b->min_y), s1 = ec_strip_of(c, b->max_y);
    if (tail->x < b->min_x) b->min_x = tail->x;
    if (tail->y < b->min_y) b->min_y = tail->y;
    if (tail->x > b->max_x) b->max_x = tail->x;
    if (tail->y > b->max_y) b->max_y = tail->y;
    uint32_t t0 = ec_strip_of(c, b->min_y), t1 = ec_strip_of(c, b->max_y);
    if (t0 < s0)
        ec_strips_add(c, (uint32_t)head->z, t0, s0 - 1);
    if (t1 > s1)
        ec_strips_add(c, (uint32_t)head->z, s1 + 1, t1);
    ec_box *g = &c->groups[head->z / EC_GROUP];
    if (tail->x < g->min_x) g->min_x = tail->x;
    if (tail->y < g->min_y) g->min_y = tail->y;
    if (tail->x > g->max_x) g->max_x = tail->x;
    if (tail->y > g->max_y) g->max_y = tail->y;
}

/* Drops the dead entries of the z-order index, keeping the order. */
static void ec_compact_zindex(ec_ctx *c)
{
    size_t k = 0;
    for (size_t j = 0; j < c->zcount; j++) {
        if (!c->zindex[j].live)
            continue;
        c->zindex[k] = c->zindex[j];
        c->zindex[k].node->zslot = (uint32_t)k;
        k++;
    }
    c->zcount = k;
    c->zdead = 0;
}

static void ec_remove(ec_ctx *c, ec_node *p)
{
    p->next->prev = p->prev;
    p->prev->next = p->next;
    if (p->zslot < c->zcount && c->zindex[p->zslot].node == p) {
        ec_zentry *e = &c->zindex[p->zslot];
        e->x = e->y = NAN;
        e->live = 0;
        p->zslot = EC_NO_SLOT;
        if (++c->zdead > 64 && 2 * c->zdead > c->zcount)
            ec_compact_zindex(c);
    }
    if (c->index_active)
        ec_grow_block(c, p->prev, p->next);
}

static double ring_signed_area(const double *xy, uint32_t start, uint32_t end)
{
    double sum = 0;
    for (uint32_t i = start, j = end - 1; i < end; j = i++)
        sum += (xy[2 * j] - xy[2 * i]) * (xy[2 * i + 1] + xy[2 * j + 1]);
    return sum;
}

/* A circular list of the ring's points: the outline counter-clockwise and
 * holes clockwise (y up), whatever their input winding. */
static ec_node *ec_linked_list(ec_ctx *c, const double *xy, uint32_t start, uint32_t end, bool outline)
{
    ec_node *last = NULL;
    if (end <= start)
        return NULL;
    if (outline == (ring_signed_area(xy, start, end) > 0)) {
        for (uint32_t i = start; i < end; i++)
            if (!(last = ec_insert(c, i, xy[2 * i], xy[2 * i + 1], last)))
                return NULL;
    } else {
        for (uint32_t i = end; i-- > start;)
            if (!(last = ec_insert(c, i, xy[2 * i], xy[2 * i + 1], last)))
                return NULL;
    }
    if (last && ec_equals(last, last->next)) {
        ec_remove(c, last);
        last = last->next;
    }
    return last;
}

/* Removes coincident and collinear points. With end == start the whole ring
 * is swept until nothing is removable; otherwise only the window from start
 * to end is healed (after a bridge or diagonal cut). */
static ec_node *ec_filter(ec_ctx *c, ec_node *start, ec_node *end)
{
    if (!start)
        return start;
    if (!end)
        end = start;
    bool full = end == start, again;
    ec_node *p = start;
    do {
        again = false;
        if (p != p->next && !p->steiner && (ec_equals(p, p->next) || ec_area(p->prev, p, p->next) == 0)) {
            if (full || p == end)
                end = p->prev;
            c->filtered_out = true;
            ec_remove(c, p);
            p = p->prev;
            again = true;
        } else if (full || p != end) {
            p = p->next;
            again = !full;
        }
    } while (again || p != end);
    return end;
}

static inline uint32_t spread_bits(uint32_t x)
{
    x = (x | (x << 8)) & 0x00FF00FFu;
    x = (x | (x << 4)) & 0x0F0F0F0Fu;
    x = (x | (x << 2)) & 0x33333333u;
    x = (x | (x << 1)) & 0x55555555u;
    return x;
}

/* Truncation to a 32-bit integer with wrap-around, so points outside the
 * outline's box (holes may stick out of invalid inputs) still get a
 * well-defined code. */
static inline uint32_t to_u32_wrap(double v)
{
    if (v >= 0 && v < 4294967296.0)
        return (uint32_t)v; /* truncates, as the reference's `| 0` does */
    if (!isfinite(v))
        return 0;
    double t = trunc(v);
    if (t >= 0 && t < 4294967296.0)
        return (uint32_t)t;
    t = fmod(t, 4294967296.0);
    if (t < 0)
        t += 4294967296.0;
    return (uint32_t)t;
}

/* Morton code of a point in the 15-bit grid over the outline's box. */
static inline int32_t ec_z_order(double x, double y, double min_x, double min_y, double inv_size)
{
    uint32_t xi = spread_bits(to_u32_wrap((x - min_x) * inv_size));
    uint32_t yi = spread_bits(to_u32_wrap((y - min_y) * inv_size));
    uint32_t z = xi | (yi << 1);
    int32_t r;
    memcpy(&r, &z, sizeof r);
    return r;
}

static inline bool point_in_triangle(double ax, double ay, double bx, double by, double cx, double cy, double px,
                                     double py)
{
    return (cx - px) * (ay - py) >= (ax - px) * (cy - py) && (ax - px) * (by - py) >= (bx - px) * (ay - py) &&
           (bx - px) * (cy - py) >= (cx - px) * (by - py);
}

/* Can p stop a, b, c from being an ear? A reflex or flat point inside the
 * triangle (its corner a excepted) does. */
static inline bool ec_blocks(const ec_node *p, const ec_node *a, const ec_node *b, const ec_node *c, double x0,
                             double y0, double x1, double y1)
{
    return p->x >= x0 && p->x <= x1 && p->y >= y0 && p->y <= y1 && !(a->x == p->x && a->y == p->y) &&
           point_in_triangle(a->x, a->y, b->x, b->y, c->x, c->y, p->x, p->y) && ec_area(p->prev, p, p->next) >= 0;
}

/* The caller has checked that the corner is convex. */
static bool ec_is_ear(const ec_node *ear)
{
    const ec_node *a = ear->prev, *b = ear, *c = ear->next;
    double x0 = min3(a->x, b->x, c->x), y0 = min3(a->y, b->y, c->y);
    double x1 = max3(a->x, b->x, c->x), y1 = max3(a->y, b->y, c->y);
    for (const ec_node *p = c->next; p != a; p = p->next)
        if (ec_blocks(p, a, b, c, x0, y0, x1, y1))
            return false;
    return true;
}

/* Can the index entry e stop a, b, c from being an ear (as ec_blocks)? */
static inline bool ec_entry_blocks(const ec_zentry *e, const ec_node *a, const ec_node *b, const ec_node *c,
                                   double x0, double y0, double x1, double y1)
{
    double px = e->x, py = e->y;
    if (!(px >= x0 && px <= x1 && py >= y0 && py <= y1) || e->node == c || (a->x == px && a->y == py))
        return false;
    if (!point_in_triangle(a->x, a->y, b->x, b->y, c->x, c->y, px, py))
        return false;
    const ec_node *p = e->node;
    return ec_area(p->prev, p, p->next) >= 0;
}

/* Morton codes interleave x in the even bits and y in the odd ones. */
#define EC_X_BITS 0x55555555u
#define EC_Y_BITS 0xAAAAAAAAu

#define EC_Z_DEPTH 2
#define EC_Z_WINDOW 32

/* Splits the cell box zmin..zmax (codes of its corners) in halves along
 * its highest differing bit, as BIGMIN/LITMAX do (Tropf and Herzog): the
 * lower half ends at *litmax, the upper half starts at *bigmin, and no code
 * between them is inside the box. */
static inline void ec_z_split(uint32_t zmin, uint32_t zmax, uint32_t *litmax, uint32_t *bigmin)
{
    uint32_t diff = zmin ^ zmax;
#if defined(__GNUC__) || defined(__clang__)
    int bit = 31 - __builtin_clz(diff);
#else
    int bit = 31;
    while (!(diff >> bit))
        bit--;
#endif
    uint32_t mask = 1u << bit, below = ((bit & 1) ? EC_Y_BITS : EC_X_BITS) & (mask - 1);
    *litmax = (zmax & ~mask) | below;
    *bigmin = (zmin | mask) & ~below;
}

/* Code ranges covering the cell box zmin..zmax, in ascending order: the
 * box halved EC_Z_DEPTH times (boxes of a single cell are not split). */
static int ec_z_ranges(uint32_t zmin, uint32_t zmax, uint32_t *out)
{
    int n = 1;
    out[0] = zmin;
    out[1] = zmax;
    for (int d = 0; d < EC_Z_DEPTH; d++) {
        /* split in place from the end, so the order stays ascending */
        int m = n;
        for (int r = n - 1; r >= 0; r--)
            m += out[2 * r] != out[2 * r + 1];
        for (int r = n - 1, w = m - 1; r >= 0; r--) {
            uint32_t lo = out[2 * r], hi = out[2 * r + 1];
            if (lo == hi) {
                out[2 * w] = lo;
                out[2 * w + 1] = hi;
                w--;
                continue;
            }
            uint32_t litmax, bigmin;
            ec_z_split(lo, hi, &litmax, &bigmin);
            out[2 * w] = bigmin;
            out[2 * w + 1] = hi;
            out[2 * w - 2] = lo;
            out[2 * w - 1] = litmax;
            w -= 2;
        }
        n = m;
    }
    return n;
}

/* First index entry in [from, count) whose code is >= z (codes ascend). */
static size_t ec_z_lower_bound(const ec_zentry *zi, size_t from, size_t count, int32_t z)
{
    size_t step = 1, lo = from, hi = from;
    while (hi < count && zi[hi].z < z) {
        lo = hi + 1;
        hi += step;
        step *= 2;
    }
    if (hi > count)
        hi = count;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (zi[mid].z < z)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* First entry at or before `at` whose code is >= z, given that the code at
 * `at` is: galloping backwards, as the start is usually close. */
static size_t ec_z_lower_bound_back(const ec_zentry *zi, size_t at, int32_t z)
{
    size_t hi = at, lo = 0, step = 1;
    while (hi >= step) {
        size_t probe = hi - step;
        if (zi[probe].z < z) {
            lo = probe + 1;
            break;
        }
        hi = probe;
        step *= 2;
    }
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (zi[mid].z < z)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* The ear test with the z-order index: only points whose Morton code lies
 * between those of the triangle's box corners can be inside it. The answer
 * is whether any of them blocks the ear, so the order they are tested in
 * is free: first the corner's last blocker, then the EC_Z_WINDOW entries
 * on each side of the ear (blockers are usually near it in z-order), as
 * the reference's two-way walk does; what is left of the code range is
 * then scanned as EC_Z_DEPTH-times-halved sub-ranges of the box, which
 * skips the cells between them, all outside the box. The skipping needs
 * codes that are plain 15-bit interleaves (every point in the grid, the
 * usual case: z_exact); otherwise the two-way walk goes on to the end. */
static bool ec_is_ear_hashed(const ec_ctx *ctx, ec_node *ear)
{
    const ec_node *a = ear->prev, *b = ear, *c = ear->next;
    double x0 = min3(a->x, b->x, c->x), y0 = min3(a->y, b->y, c->y);
    double x1 = max3(a->x, b->x, c->x), y1 = max3(a->y, b->y, c->y);
    const ec_zentry *zi = ctx->zindex;
    size_t slot = ear->zslot, count = ctx->zcount;
    if (slot >= count)
        return ec_is_ear(ear);
    /* the point that blocked this corner last time often still does; it
     * is one of the points the scans below would test, so finding it
     * settles the answer */
    const ec_node *last_blocker = ear->blocker;
    if (last_blocker && last_blocker->zslot < count && zi[last_blocker->zslot].node == last_blocker &&
        last_blocker != ear && ec_entry_blocks(&zi[last_blocker->zslot], a, b, c, x0, y0, x1, y1))
        return false;
    int32_t min_z = ec_z_order(x0, y0, ctx->min_x, ctx->min_y, ctx->inv_size);
    int32_t max_z = ec_z_order(x1, y1, ctx->min_x, ctx->min_y, ctx->inv_size);
    /* blockers are usually close to the ear in z-order: look there first */
    size_t window = ctx->z_exact ? EC_Z_WINDOW : count;
    size_t first = slot > window ? slot - window : 0, last = count - slot > window ? slot + window : count - 1;
    bool low_done = false, high_done = false;
    for (size_t k = slot; k-- > first;) {
        const ec_zentry *e = &zi[k];
        if (e->z < min_z) {
            if (e->live) {
                low_done = true;
                break;
            }
            continue;
        }
        if (ec_entry_blocks(e, a, b, c, x0, y0, x1, y1)) {
            ear->blocker = e->node;
            return false;
        }
    }
    for (size_t k = slot + 1; k <= last; k++) {
        const ec_zentry *e = &zi[k];
        if (e->z > max_z) {
            if (e->live) {
                high_done = true;
                break;
            }
            continue;
        }
        if (ec_entry_blocks(e, a, b, c, x0, y0, x1, y1)) {
            ear->blocker = e->node;
            return false;
        }
    }
    low_done = low_done || first == 0;
    high_done = high_done || last == count - 1;
    if (low_done && high_done)
        return true;
    /* the rest of the code range, halved EC_Z_DEPTH times so as to skip
     * runs of cells outside the box (only with exact codes: window < count) */
    uint32_t ranges[2 << EC_Z_DEPTH];
    int n = ec_z_ranges((uint32_t)min_z, (uint32_t)max_z, ranges);
    size_t k = low_done ? first : ec_z_lower_bound_back(zi, first, min_z);
    for (int r = 0; r < n; r++) {
        int32_t lo = (int32_t)ranges[2 * r], hi = (int32_t)ranges[2 * r + 1];
        if (r > 0)
            k = ec_z_lower_bound(zi, k, count, lo);
        for (; k < count && zi[k].z <= hi; k++) {
            if (k >= first && k <= last) {
                if (high_done)
                    return true;
                k = last;
                continue;
            }
            if (ec_entry_blocks(&zi[k], a, b, c, x0, y0, x1, y1)) {
                ear->blocker = zi[k].node;
                return false;
            }
        }
    }
    return true;
}

static inline bool on_segment(const ec_node *p, const ec_node *q, const ec_node *r)
{
    return q->x <= max2(p->x, r->x) && q->x >= min2(p->x, r->x) && q->y <= max2(p->y, r->y) &&
           q->y >= min2(p->y, r->y);
}

/* Segments p1q1 and p2q2 cross; with include_boundary, touching counts. */
static bool ec_intersects(const ec_node *p1, const ec_node *q1, const ec_node *p2, const ec_node *q2,
                          bool include_boundary)
{
    double o1 = ec_area(p1, q1, p2), o2 = ec_area(p1, q1, q2);
    double o3 = ec_area(p2, q2, p1), o4 = ec_area(p2, q2, q1);
    if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
        return true;
    if (!include_boundary)
        return false;
    if (o1 == 0 && on_segment(p1, p2, q1))
        return true;
    if (o2 == 0 && on_segment(p1, q2, q1))
        return true;
    if (o3 == 0 && on_segment(p2, p1, q2))
        return true;
    if (o4 == 0 && on_segment(p2, q1, q2))
        return true;
    return false;
}

static bool ec_intersects_polygon(const ec_node *a, const ec_node *b)
{
    double min_x = min2(a->x, b->x), max_x = max2(a->x, b->x);
    double min_y = min2(a->y, b->y), max_y = max2(a->y, b->y);
    const ec_node *p = a;
    do {
        const ec_node *n = p->next;
        if (!((p->x > max_x && n->x > max_x) || (p->x < min_x && n->x < min_x) || (p->y > max_y && n->y > max_y) ||
              (p->y < min_y && n->y < min_y)) &&
            p->i != a->i && n->i != a->i && p->i != b->i && n->i != b->i && ec_intersects(p, n, a, b, true))
            return true;
        p = n;
    } while (p != a);
    return false;
}

static bool ec_locally_inside(const ec_node *a, const ec_node *b)
{
    return ec_area(a->prev, a, a->next) < 0 ? ec_area(a, b, a->next) >= 0 && ec_area(a, a->prev, b) >= 0
                                            : ec_area(a, b, a->prev) < 0 || ec_area(a, a->next, b) < 0;
}

static bool ec_middle_inside(const ec_node *a, const ec_node *b)
{
    const ec_node *p = a;
    bool inside = false;
    double px = (a->x + b->x) / 2, py = (a->y + b->y) / 2;
    do {
        const ec_node *n = p->next;
        if ((p->y > py) != (n->y > py) && px < (n->x - p->x) * (py - p->y) / (n->y - p->y) + p->x)
            inside = !inside;
        p = n;
    } while (p != a);
    return inside;
}

static bool ec_is_valid_diagonal(const ec_node *a, const ec_node *b)
{
    bool zero_length = ec_equals(a, b) && ec_area(a->prev, a, a->next) > 0 && ec_area(b->prev, b, b->next) > 0;
    return a->next->i != b->i &&
           (zero_length || (ec_locally_inside(a, b) && ec_locally_inside(b, a) &&
                            (ec_area(a->prev, a, b->prev) != 0 || ec_area(a, b->prev, b) != 0))) &&
           !ec_intersects_polygon(a, b) && (zero_length || ec_middle_inside(a, b));
}

/* Links a and b by a bridge, duplicating both: splits one ring in two, or
 * merges a hole into the outline. Returns the copy of b. */
static ec_node *ec_split_polygon(ec_ctx *c, ec_node *a, ec_node *b)
{
    ec_node *a2 = ec_alloc(c, a->i, a->x, a->y);
    ec_node *b2 = ec_alloc(c, b->i, b->x, b->y);
    if (!a2 || !b2)
        return NULL;
    ec_node *an = a->next, *bp = b->prev;
    a->next = b;
    b->prev = a;
    a2->next = an;
    an->prev = a2;
    b2->next = a2;
    a2->prev = b2;
    bp->next = b2;
    b2->prev = bp;
    return b2;
}

/* Cuts off triangles where two consecutive segments cross (a small self-
 * intersection: a-p crosses p.next-b), so the clipper can go on. */
static ec_node *ec_cure_local_intersections(ec_ctx *c, ec_node *start)
{
    ec_node *p = start;
    bool cured = false;
    do {
        ec_node *a = p->prev, *b = p->next->next;
        if (ec_intersects(a, p, p->next, b, false) && ec_locally_inside(a, b) && ec_locally_inside(b, a)) {
            ec_emit(c, a, p, b);
            ec_remove(c, p);
            ec_remove(c, p->next);
            p = start = b;
            cured = true;
        }
        p = p->next;
    } while (p != start);
    return cured ? ec_filter(c, p, NULL) : p;
}

static void ec_push(ec_ctx *c, ec_node *ear)
{
    if (c->stack_count == c->stack_capacity) {
        size_t cap = c->stack_capacity ? c->stack_capacity * 2 : 16;
        ec_node **s = geo_realloc(c->allocator, c->stack, c->stack_capacity * sizeof *s, cap * sizeof *s);
        if (!s) {
            c->failed = true;
            return;
        }
        c->stack = s;
        c->stack_capacity = cap;
    }
    c->stack[c->stack_count++] = ear;
}

/* Last resort: find a valid diagonal and clip both halves separately
 * (pushed so that the first half is processed first, as recursion would). */
static void ec_split_earcut(ec_ctx *c, ec_node *start)
{
    ec_node *a = start;
    do {
        ec_node *b = a->next->next;
        while (b != a->prev) {
            if (a->i != b->i && ec_is_valid_diagonal(a, b)) {
                ec_node *d = ec_split_polygon(c, a, b);
                if (!d)
                    return;
                a = ec_filter(c, a, a->next);
                d = ec_filter(c, d, d->next);
                ec_push(c, d);
                ec_push(c, a);
                return;
            }
            b = b->next;
        }
        a = a->next;
    } while (a != start);
}

static bool ec_reserve_index(ec_ctx *c, size_t n)
{
    if (n <= c->zcapacity)
        return true;
    /* the first ring indexed is the largest but for a few bridge copies */
    size_t cap = n + n / 8 + 16;
    ec_zentry *a = geo_realloc(c->allocator, c->zindex, c->zindex_bytes, cap * sizeof *a);
    if (a) {
        c->zindex = a;
        c->zindex_bytes = cap * sizeof *a;
    }
    ec_zentry *b = a ? geo_realloc(c->allocator, c->zscratch, c->zscratch_bytes, cap * sizeof *b) : NULL;
    if (b) {
        c->zscratch = b;
        c->zscratch_bytes = cap * sizeof *b;
    }
    if (!a || !b) {
        c->failed = true;
        return false;
    }
    c->zcapacity = cap;
    return true;
}

/* One stable counting pass of the radix sort on byte `shift` of the codes
 * taken as unsigned; false (and nothing moved) when all share that byte. */
static bool ec_radix_pass(size_t n, const ec_zentry *src, ec_zentry *dst, unsigned shift)
{
    size_t counts[256] = {0};
    for (size_t i = 0; i < n; i++)
        counts[((uint32_t)src[i].z >> shift) & 0xff]++;
    if (counts[((uint32_t)src[0].z >> shift) & 0xff] == n)
        return false;
    size_t sum = 0;
    for (int b = 0; b < 256; b++) {
        size_t k = counts[b];
        counts[b] = sum;
        sum += k;
    }
    for (size_t i = 0; i < n; i++)
        dst[counts[((uint32_t)src[i].z >> shift) & 0xff]++] = src[i];
    return true;
}

/* Builds the z-order index of the ring: its points in ring order, then a
 * stable sort by code (insertion sort on the signed codes for short rings,
 * else LSD radix on the codes as unsigned, as the reference does). */
static void ec_index_curve(ec_ctx *c, ec_node *start)
{
    size_t n = 0;
    ec_node *p = start;
    do {
        n++;
        p = p->next;
    } while (p != start);
    if (!ec_reserve_index(c, n))
        return;
    ec_zentry *zi = c->zindex;
    n = 0;
    p = start;
    c->z_exact = true;
    do {
        double gx = (p->x - c->min_x) * c->inv_size, gy = (p->y - c->min_y) * c->inv_size;
        if (!(gx >= 0 && gx < 32768.0 && gy >= 0 && gy < 32768.0))
            c->z_exact = false;
        p->z = ec_z_order(p->x, p->y, c->min_x, c->min_y, c->inv_size);
        ec_zentry *e = &zi[n++];
        e->x = p->x;
        e->y = p->y;
        e->z = p->z;
        e->live = 1;
        e->node = p;
        p = p->next;
    } while (p != start);
    if (n <= 32) {
        for (size_t i = 1; i < n; i++) {
            ec_zentry x = zi[i];
            size_t j = i;
            while (j > 0 && zi[j - 1].z > x.z) {
                zi[j] = zi[j - 1];
                j--;
            }
            zi[j] = x;
        }
    } else {
        ec_zentry *src = zi, *dst = c->zscratch;
        for (unsigned shift = 0; shift < 32; shift += 8) {
            if (ec_radix_pass(n, src, dst, shift)) {
                ec_zentry *t = src;
                src = dst;
                dst = t;
            }
        }
        if (src != zi) {
            c->zindex = src;
            c->zscratch = zi;
            zi = src;
        }
    }
    for (size_t i = 0; i < n; i++)
        zi[i].node->zslot = (uint32_t)i;
    c->zcount = n;
    c->zdead = 0;
}

/* The main ear slicing loop. When a lap finds no ear it filters collinear
 * and duplicate points (as long as that removes any), then cures small
 * local self-intersections once, and finally splits the rest along a valid
 * diagonal. The reference recurses for the split; here the halves go on a
 * work stack, so no input can exhaust the C stack. */
static void ec_run(ec_ctx *c, ec_node *first)
{
    ec_push(c, first);
    while (c->stack_count > 0 && !c->failed) {
        ec_node *ear = c->stack[--c->stack_count];
        if (!ear)
            continue;
        if (c->inv_size != 0)
            ec_index_curve(c, ear);
        ec_node *stop = ear;
        bool cured = false;
        while (ear->prev != ear->next && !c->failed) {
            ec_node *prev = ear->prev, *next = ear->next;
            if (ec_area(prev, ear, next) < 0 && (c->inv_size != 0 ? ec_is_ear_hashed(c, ear) : ec_is_ear(ear))) {
                ec_emit(c, prev, ear, next);
                ec_remove(c, ear);
                ear = next;
                stop = next;
                continue;
            }
            ear = next;
            if (ear == stop) {
                c->filtered_out = false;
                ear = ec_filter(c, ear, NULL);
                if (c->filtered_out) {
                    stop = ear;
                    continue;
                }
                if (!cured) {
                    ear = ec_cure_local_intersections(c, ear);
                    stop = ear;
                    cured = true;
                    continue;
                }
                ec_split_earcut(c, ear);
                break;
            }
        }
    }
}

static ec_node *ec_leftmost(ec_node *start)
{
    ec_node *p = start, *leftmost = start;
    do {
        if (p->x < leftmost->x || (p->x == leftmost->x && p->y < leftmost->y))
            leftmost = p;
        p = p->next;
    } while (p != start);
    return leftmost;
}

static bool ec_sector_contains_sector(const ec_node *m, const ec_node *p)
{
    return ec_area(m->prev, m, p->prev) < 0 && ec_area(p->next, m, m->next) < 0;
}

/* Indexes the ring run head..stop (exclusive; head == stop: the whole
 * ring) as blocks of EC_BLOCK edges, each box covering both ends of its
 * edges. */
static void ec_index_segment(ec_ctx *c, ec_node *head, ec_node *stop)
{
    ec_node *p = head;
    do {
        if (c->block_count == c->block_capacity) {
            size_t cap = c->block_capacity ? c->block_capacity * 2 : 64;
            ec_block *b = geo_realloc(c->allocator, c->blocks, c->blocks_bytes, cap * sizeof *b);
            if (!b) {
                c->failed = true;
                return;
            }
            c->blocks = b;
            c->blocks_bytes = cap * sizeof *b;
            uint32_t *st = geo_realloc(c->allocator, c->stamps, c->stamps_bytes, cap * sizeof *st);
            if (!st) {
                c->failed = true;
                return;
            }
            c->stamps_bytes = cap * sizeof *st;
            memset(st + c->block_capacity, 0, (cap - c->block_capacity) * sizeof *st);
            c->stamps = st;
            c->block_capacity = cap;
        }
        size_t group = c->block_count / EC_GROUP;
        if (group >= c->group_capacity) {
            size_t cap = c->group_capacity ? c->group_capacity * 2 : 16;
            ec_box *g = geo_realloc(c->allocator, c->groups, c->group_capacity * sizeof *g, cap * sizeof *g);
            if (!g) {
                c->failed = true;
                return;
            }
            c->groups = g;
            c->group_capacity = cap;
        }
        size_t index = c->block_count++;
        ec_block *b = &c->blocks[index];
        b->head = p;
        b->min_x = b->min_y = INFINITY;
        b->max_x = b->max_y = -INFINITY;
        int k = 0;
        do {
            ec_node *n = p->next;
            p->z = (int32_t)index;
            b->min_x = min2(b->min_x, min2(p->x, n->x));
            b->max_x = max2(b->max_x, max2(p->x, n->x));
            b->min_y = min2(b->min_y, min2(p->y, n->y));
            b->max_y = max2(b->max_y, max2(p->y, n->y));
            p = n;
        } while (++k < EC_BLOCK && p != stop);
        b->stop = p;
        ec_strips_add(c, (uint32_t)index, ec_strip_of(c, b->min_y), ec_strip_of(c, b->max_y));
        ec_box *g = &c->groups[group];
        if (index % EC_GROUP == 0) {
            g->min_x = b->min_x;
            g->min_y = b->min_y;
            g->max_x = b->max_x;
            g->max_y = b->max_y;
        } else {
            g->min_x = min2(g->min_x, b->min_x);
            g->min_y = min2(g->min_y, b->min_y);
            g->max_x = max2(g->max_x, b->max_x);
            g->max_y = max2(g->max_y, b->max_y);
        }
    } while (p != stop);
}

static inline bool ec_dead(const ec_node *p)
{
    return p->prev->next != p;
}

static ec_node *ec_live_stop(ec_block *b)
{
    while (ec_dead(b->stop))
        b->stop = b->stop->next;
    return b->stop;
}

static ec_node *ec_live_head(ec_block *b)
{
    while (ec_dead(b->head))
        b->head = b->head->next;
    return b->head;
}

static bool ec_push_candidate(ec_ctx *c, size_t *count, double max_x, uint32_t index)
{
    if (*count == c->cand_capacity) {
        size_t cap = c->cand_capacity ? c->cand_capacity * 2 : 64;
        ec_candidate *n = geo_realloc(c->allocator, c->cand, c->cand_capacity * sizeof *n, cap * sizeof *n);
        if (!n) {
            c->failed = true;
            return false;
        }
        c->cand = n;
        c->cand_capacity = cap;
    }
    c->cand[*count].max_x = max_x;
    c->cand[*count].index = index;
    ++*count;
    return true;
}

/* Rightmost box first; block order among equals. */
static int ec_compare_candidates(const void *pa, const void *pb)
{
    const ec_candidate *a = pa, *b = pb;
    if (a->max_x != b->max_x)
        return a->max_x > b->max_x ? -1 : 1;
    return a->index < b->index ? -1 : a->index > b->index;
}

/* David Eberly's bridge: cast a ray left from the hole's leftmost point,
 * take the nearest outline segment it hits, and connect to that segment's
 * endpoint unless an outline corner lies inside the triangle so formed, in
 * which case the corner with the smallest angle to the ray wins. The block
 * index skips ring runs that cannot matter. */
static ec_node *ec_find_hole_bridge(ec_ctx *c, ec_node *hole, ec_node *outer)
{
    ec_node *p = outer, *m = NULL;
    double hx = hole->x, hy = hole->y, qx = -INFINITY;
    if (ec_equals(hole, p))
        return p;
    /* The blocks the leftward ray can reach, rightmost first: the nearest
     * hit is found early and the rest are cut off by their boxes. The
     * result must be the one a scan in block order gives (the first hit in
     * that order wins ties, and the first node found on the hole point
     * ends the search), so every visit carries its position in that order. */
    size_t cand_count = 0;
    const ec_strip *strip = &c->strips[ec_strip_of(c, hy)];
    for (uint32_t si = 0; si < strip->count; si++) {
        uint32_t bi = strip->blocks[si];
        const ec_block *b = &c->blocks[bi];
        if (hy < b->min_y || hy > b->max_y || b->min_x > hx)
            continue;
        if (!ec_push_candidate(c, &cand_count, b->max_x, bi))
            return NULL;
    }
    if (cand_count <= 16) {
        for (size_t i = 1; i < cand_count; i++) {
            ec_candidate x = c->cand[i];
            size_t j = i;
            while (j > 0 && ec_compare_candidates(&c->cand[j - 1], &x) > 0) {
                c->cand[j] = c->cand[j - 1];
                j--;
            }
            c->cand[j] = x;
        }
    } else {
        qsort(c->cand, cand_count, sizeof *c->cand, ec_compare_candidates);
    }
    uint64_t m_order = UINT64_MAX, touch_order = UINT64_MAX;
    ec_node *touch = NULL;
    for (size_t k = 0; k < cand_count; k++) {
        ec_block *b = &c->blocks[c->cand[k].index];
        /* touching nodes lie in boxes reaching the hole point */
        if (b->max_x < qx || (touch && b->max_x < hx))
            break;
        uint64_t order = (uint64_t)c->cand[k].index << 32;
        ec_node *stop = ec_live_stop(b);
        p = ec_live_head(b);
        do {
            if (!ec_dead(p)) {
                if (order >= touch_order)
                    break;
                if (ec_equals(hole, p->next)) {
                    touch = p->next;
                    touch_order = order;
                    break;
                }
                if (hy <= p->y && hy >= p->next->y && p->next->y != p->y) {
                    double x = p->x + (hy - p->y) * (p->next->x - p->x) / (p->next->y - p->y);
                    if (x <= hx && (x > qx || (x == qx && order < m_order))) {
                        qx = x;
                        m_order = order;
                        m = p->x < p->next->x ? p : p->next;
                        if (x == hx) { /* the hole touches the outline */
                            touch = m;
                            touch_order = order;
                            break;
                        }
                    }
                }
            }
            order += 2;
            p = p->next;
        } while (p != stop);
    }
    if (touch)
        return touch;
    if (!m)
        return NULL;
    double mx = m->x, my = m->y, tan_min = INFINITY;
    double tmin_y = min2(hy, my), tmax_y = max2(hy, my);
    /* the blocks whose boxes meet the triangle's, from the strips it
     * spans, each once, in block order (ties depend on the order) */
    cand_count = 0;
    if (++c->stamp == 0) {
        memset(c->stamps, 0, c->block_count * sizeof *c->stamps);
        c->stamp = 1;
    }
    for (uint32_t si = ec_strip_of(c, tmin_y), s1 = ec_strip_of(c, tmax_y); si <= s1; si++) {
        const ec_strip *st = &c->strips[si];
        for (uint32_t k = 0; k < st->count; k++) {
            uint32_t bi = st->blocks[k];
            const ec_block *b = &c->blocks[bi];
            if (c->stamps[bi] == c->stamp || b->max_x < mx || b->min_x > hx || b->max_y < tmin_y ||
                b->min_y > tmax_y)
                continue;
            c->stamps[bi] = c->stamp;
            if (!ec_push_candidate(c, &cand_count, 0, bi))
                return NULL;
        }
    }
    if (cand_count <= 16) {
        for (size_t i = 1; i < cand_count; i++) {
            ec_candidate x = c->cand[i];
            size_t j = i;
            while (j > 0 && c->cand[j - 1].index > x.index) {
                c->cand[j] = c->cand[j - 1];
                j--;
            }
            c->cand[j] = x;
        }
    } else {
        qsort(c->cand, cand_count, sizeof *c->cand, ec_compare_candidates);
    }
    for (size_t k = 0; k < cand_count; k++) {
        ec_block *b = &c->blocks[c->cand[k].index];
        ec_node *stop = ec_live_stop(b);
        p = ec_live_head(b);
        do {
            if (!ec_dead(p) && hx >= p->x && p->x >= mx && hx != p->x &&
                point_in_triangle(hy < my ? hx : qx, hy, mx, my, hy < my ? qx : hx, hy, p->x, p->y)) {
                double tan = fabs(hy - p->y) / (hx - p->x);
                /* a hole point on p's horizontal edge (T-junction) bridges along that edge */
                if ((ec_locally_inside(p, hole) || (p->y == hy && p->next->y == hy && p->next->x > hx)) &&
                    (tan < tan_min ||
                     (tan == tan_min && (p->x > m->x || (p->x == m->x && ec_sector_contains_sector(m, p)))))) {
                    m = p;
                    tan_min = tan;
                }
            }
            p = p->next;
        } while (p != stop);
    }
    return m;
}

typedef struct ec_hole {
    ec_node *leftmost;
    uint32_t order;
} ec_hole;

/* Left to right; holes whose leftmost points meet go counter-clockwise, so
 * the bridge of each is the point where they meet. */
static int ec_compare_holes(const void *pa, const void *pb)
{
    const ec_hole *ha = pa, *hb = pb;
    const ec_node *a = ha->leftmost, *b = hb->leftmost;
    double r = a->x - b->x;
    if (r == 0)
        r = a->y - b->y;
    if (r == 0)
        r = (a->next->y - a->y) / (a->next->x - a->x) - (b->next->y - b->y) / (b->next->x - b->x);
    if (r < 0)
        return -1;
    if (r > 0)
        return 1;
    /* equal or NaN: keep input order, as a stable sort would */
    return ha->order < hb->order ? -1 : ha->order > hb->order;
}

static ec_node *ec_eliminate_holes(ec_ctx *c, const geo_polygon2d *poly, ec_node *outer)
{
    uint32_t holes = poly->ring_count - 1;
    ec_hole *queue = geo_alloc(c->allocator, (size_t)holes * sizeof *queue);
    if (!queue) {
        c->failed = true;
        return outer;
    }
    uint32_t n = 0;
    for (uint32_t r = 1; r < poly->ring_count; r++) {
        ec_node *list = ec_linked_list(c, poly->xy, poly->ring_offsets[r], poly->ring_offsets[r + 1], false);
        if (c->failed)
            break;
        if (!list)
            continue;
        if (list == list->next)
            list->steiner = true;
        queue[n].leftmost = ec_leftmost(list);
        queue[n].order = n;
        n++;
    }
    qsort(queue, n, sizeof *queue, ec_compare_holes);
    c->block_count = 0;
    /* about 32 points per strip */
    {
        double min_y = outer->y, max_y = outer->y;
        const ec_node *p = outer;
        do {
            min_y = min2(min_y, p->y);
            max_y = max2(max_y, p->y);
            p = p->next;
        } while (p != outer);
        uint32_t total = poly->ring_offsets[poly->ring_count];
        uint32_t strips = max_y > min_y ? total / 32 + 1 : 1;
        if (strips > 4096)
            strips = 4096;
        c->strips = geo_alloc(c->allocator, (size_t)strips * sizeof *c->strips);
        if (!c->strips) {
            c->failed = true;
        } else {
            memset(c->strips, 0, (size_t)strips * sizeof *c->strips);
            c->strip_count = strips;
        }
        c->strip_min_y = min_y;
        c->strip_scale = max_y > min_y ? strips / (max_y - min_y) : 0;
    }
    if (!c->failed)
        ec_index_segment(c, outer, outer);
    c->index_active = true;
    for (uint32_t h = 0; h < n && !c->failed; h++) {
        ec_node *hole = queue[h].leftmost;
        ec_node *bridge = ec_find_hole_bridge(c, hole, outer);
        if (!bridge)
            continue;
        ec_node *reverse = ec_split_polygon(c, bridge, hole);
        if (!reverse)
            break;
        /* the splice runs bridge -> hole ... -> reverse -> bridge copy -> old next */
        ec_index_segment(c, bridge, reverse->next->next);
        ec_filter(c, reverse, reverse->next);
        outer = ec_filter(c, bridge, bridge->next);
    }
    c->index_active = false;
    geo_free(c->allocator, queue, (size_t)holes * sizeof *queue);
    return c->failed ? outer : ec_filter(c, outer, NULL);
}

/* Triangles as earcut emits them: counter-clockwise with y up. */
static geo_status earcut_triangulate(const geo_polygon2d *poly, const geo_allocator *allocator, uint32_t **tris,
                                     size_t *tri_count, size_t *tri_bytes)
{
    ec_ctx c;
    memset(&c, 0, sizeof c);
    c.allocator = allocator;
    uint32_t total = poly->ring_offsets[poly->ring_count];
    c.chunk_size = (size_t)total + 2 * poly->ring_count + 64;
    /* a triangle per node at most: no reallocation in the common case */
    c.tri_capacity = c.chunk_size;
    c.tris = geo_alloc(allocator, geo_array_bytes(c.tri_capacity, 3 * sizeof(uint32_t)));
    if (!c.tris)
        return geo_fail_oom();
    *tris = NULL;
    *tri_count = 0;
    uint32_t outer_len = poly->ring_offsets[1];
    ec_node *outer = ec_linked_list(&c, poly->xy, 0, outer_len, true);
    if (!c.failed && outer && outer->next != outer->prev) {
        if (poly->ring_count > 1)
            outer = ec_eliminate_holes(&c, poly, outer);
        if (total > 80 && !c.failed) {
            const double *xy = poly->xy;
            double min_x = xy[0], min_y = xy[1], max_x = min_x, max_y = min_y;
            for (uint32_t i = 1; i < outer_len; i++) {
                double x = xy[2 * i], y = xy[2 * i + 1];
                if (x < min_x) min_x = x;
                if (y < min_y) min_y = y;
                if (x > max_x) max_x = x;
                if (y > max_y) max_y = y;
            }
            double size = max2(max_x - min_x, max_y - min_y);
            c.min_x = min_x;
            c.min_y = min_y;
            c.inv_size = size != 0 ? 32767.0 / size : 0;
        }
        if (!c.failed)
            ec_run(&c, outer);
    }
    ec_free(&c);
    if (c.failed) {
        geo_free(allocator, c.tris, c.tri_capacity * 3 * sizeof(uint32_t));
        return geo_fail_oom();
    }
    *tris = c.tris;
    *tri_count = c.tri_count;
    *tri_bytes = c.tri_capacity * 3 * sizeof(uint32_t);
    return GEO_OK;
}

/* ---- the book's convex fan and vector method (§4.13) -------------------- */

static double tri_area2(const double *xy, uint32_t a, uint32_t b, uint32_t c)
{
    return (xy[2 * b] - xy[2 * a]) * (xy[2 * c + 1] - xy[2 * a + 1]) -
           (xy[2 * b + 1] - xy[2 * a + 1]) * (xy[2 * c] - xy[2 * a]);
}

typedef struct index_list {
    uint32_t *v;
    size_t n, cap;
    const geo_allocator *allocator; /* NULL: the C library */
} index_list;

static bool list_push(index_list *l, uint32_t x)
{
    if (l->n == l->cap) {
        size_t cap = l->cap ? l->cap * 2 : 16;
        uint32_t *v = geo_realloc(l->allocator, l->v, l->cap * sizeof *v, cap * sizeof *v);
        if (!v)
            return false;
        l->v = v;
        l->cap = cap;
    }
    l->v[l->n++] = x;
    return true;
}

typedef struct point_list {
    double *xy;
    size_t n, cap;
    const geo_allocator *allocator; /* NULL: the C library */
} point_list;

static bool points_push(point_list *l, double x, double y, uint32_t *index)
{
    if (l->n == l->cap) {
        size_t cap = l->cap ? l->cap * 2 : 64;
        double *v = geo_realloc(l->allocator, l->xy, l->cap * 2 * sizeof *v, cap * 2 * sizeof *v);
        if (!v)
            return false;
        l->xy = v;
        l->cap = cap;
    }
    l->xy[2 * l->n] = x;
    l->xy[2 * l->n + 1] = y;
    *index = (uint32_t)l->n++;
    return true;
}

/* Fan from the first corner, dropping zero-area triangles (collinear
 * corners of a convex piece). */
static bool fan_emit(const double *xy, const uint32_t *ring, size_t n, index_list *tris)
{
    for (size_t i = 1; i + 1 < n; i++) {
        if (tri_area2(xy, ring[0], ring[i], ring[i + 1]) == 0)
            continue;
        if (!list_push(tris, ring[0]) || !list_push(tris, ring[i]) || !list_push(tris, ring[i + 1]))
            return false;
    }
    return true;
}

/* The vector method: a corner whose cross product (v_i - v_{i-1}) x
 * (v_{i+1} - v_i) has the wrong sign is concave; extend the edge arriving
 * at it until it meets the boundary and split the polygon along that
 * segment, which leaves the corner convex in both pieces. Repeat on the
 * pieces until all are convex, then fan them. */
static geo_status vector_triangulate(point_list *pts, const uint32_t *ring_in, size_t n_in, index_list *tris,
                                     uint64_t *steiner)
{
    geo_status status = GEO_OK;
    /* pieces as a stack of index rings */
    const geo_allocator *a = tris->allocator;
    index_list pending = {.allocator = a}; /* concatenated rings */
    index_list sizes = {.allocator = a};
    for (size_t i = 0; i < n_in; i++)
        if (!list_push(&pending, ring_in[i]))
            goto oom;
    if (!list_push(&sizes, (uint32_t)n_in))
        goto oom;
    size_t guard = 0, guard_max = 8 * n_in + 64;
    while (sizes.n > 0) {
        size_t n = sizes.v[--sizes.n];
        const size_t ring_bytes = n * sizeof(uint32_t);
        uint32_t *ring = geo_alloc(a, ring_bytes);
        if (!ring)
            goto oom;
        memcpy(ring, pending.v + pending.n - n, n * sizeof *ring);
        pending.n -= n;
        const double *xy = pts->xy;
        /* orientation of the piece */
        double area = 0;
        for (size_t i = 0; i < n; i++) {
            size_t j = (i + 1) % n;
            area += xy[2 * ring[i]] * xy[2 * ring[j] + 1] - xy[2 * ring[j]] * xy[2 * ring[i] + 1];
        }
        if (n < 3 || area == 0) {
            geo_free(a, ring, ring_bytes);
            continue;
        }
        double orient = area > 0 ? 1.0 : -1.0;
        size_t concave = n;
        for (size_t i = 0; i < n && concave == n; i++) {
            uint32_t a = ring[(i + n - 1) % n], b = ring[i], c = ring[(i + 1) % n];
            if (tri_area2(xy, a, b, c) * orient < 0)
                concave = i;
        }
        if (concave == n) {
            bool ok = fan_emit(xy, ring, n, tris);
            geo_free(a, ring, ring_bytes);
            if (!ok)
                goto oom;
            continue;
        }
        if (++guard > guard_max) {
            geo_free(a, ring, ring_bytes);
            status = geo_fail(GEO_ERR_INVALID_DATA, "vector method: polygon is not simple");
            goto done;
        }
        uint32_t prev = ring[(concave + n - 1) % n], v = ring[concave];
        double ox = xy[2 * v], oy = xy[2 * v + 1];
        double dx = ox - xy[2 * prev], dy = oy - xy[2 * prev + 1];
        /* nearest boundary crossing of the ray v + t d, t > 0 */
        double best_t = INFINITY, best_s = 0;
        size_t best_edge = n;
        for (size_t e = 0; e < n; e++) {
            size_t e1 = (e + 1) % n;
            if (e == concave || e1 == concave)
                continue;
            double ax = xy[2 * ring[e]], ay = xy[2 * ring[e] + 1];
            double bx = xy[2 * ring[e1]], by = xy[2 * ring[e1] + 1];
            double ex = bx - ax, ey = by - ay;
            double den = dx * ey - dy * ex;
            if (den == 0)
                continue;
            double t = ((ax - ox) * ey - (ay - oy) * ex) / den;
            double s = ((ax - ox) * dy - (ay - oy) * dx) / den;
            if (t > 0 && s >= 0 && s <= 1 && t < best_t) {
                best_t = t;
                best_s = s;
                best_edge = e;
            }
        }
        if (best_edge == n) {
            geo_free(a, ring, ring_bytes);
            status = geo_fail(GEO_ERR_INVALID_DATA, "vector method: polygon is not simple");
            goto done;
        }
        size_t e0 = best_edge, e1 = (best_edge + 1) % n;
        uint32_t hit;
        if (best_s == 0) {
            hit = ring[e0];
        } else if (best_s == 1) {
            hit = ring[e1];
        } else {
            double hx = xy[2 * ring[e0]] + best_s * (xy[2 * ring[e1]] - xy[2 * ring[e0]]);
            double hy = xy[2 * ring[e0] + 1] + best_s * (xy[2 * ring[e1] + 1] - xy[2 * ring[e0] + 1]);
            if (!points_push(pts, hx, hy, &hit)) {
                geo_free(a, ring, ring_bytes);
                goto oom;
            }
            (*steiner)++;
        }
        /* piece A: v .. ring[e0], hit   piece B: hit, ring[e1] .. v */
        size_t count_a = 0, count_b = 0;
        for (size_t k = concave;; k = (k + 1) % n) {
            if (!list_push(&pending, ring[k])) {
                geo_free(a, ring, ring_bytes);
                goto oom;
            }
            count_a++;
            if (k == e0)
                break;
        }
        if (hit != ring[e0]) {
            if (!list_push(&pending, hit)) {
                geo_free(a, ring, ring_bytes);
                goto oom;
            }
            count_a++;
        }
        if (!list_push(&sizes, (uint32_t)count_a)) {
            geo_free(a, ring, ring_bytes);
            goto oom;
        }
        if (hit != ring[e1]) {
            if (!list_push(&pending, hit)) {
                geo_free(a, ring, ring_bytes);
                goto oom;
            }
            count_b++;
        }
        for (size_t k = e1;; k = (k + 1) % n) {
            if (!list_push(&pending, ring[k])) {
                geo_free(a, ring, ring_bytes);
                goto oom;
            }
            count_b++;
            if (k == concave)
                break;
        }
        geo_free(a, ring, ring_bytes);
        if (!list_push(&sizes, (uint32_t)count_b))
            goto oom;
    }
    goto done;
oom:
    status = geo_fail_oom();
done:
    geo_free(a, pending.v, pending.cap * sizeof *pending.v);
    geo_free(a, sizes.v, sizes.cap * sizeof *sizes.v);
    return status;
}

/* ---- 2D entry point ------------------------------------------------------ */

static const char *const method_names[] = {[GEO_TRIANGULATE_EAR] = "ear", [GEO_TRIANGULATE_CDT] = "cdt",
                                           [GEO_TRIANGULATE_FAN] = "fan", [GEO_TRIANGULATE_VECTOR] = "vector"};

const char *geo_triangulate_method_name(geo_triangulate_method method)
{
    return geo_enum_name(method_names, GEO_COUNT_OF(method_names), (int)method);
}

geo_status geo_triangulate_method_from_name(const char *name, geo_triangulate_method *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(method_names, GEO_COUNT_OF(method_names), "method", name, &value);
    if (!s)
        *out = (geo_triangulate_method)value;
    return s;
}

geo_triangulate_options geo_triangulate_options_default(void)
{
    geo_triangulate_options o;
    memset(&o, 0, sizeof o);
    return o;
}

void geo_triangulation_free(geo_triangulation *t)
{
    if (!t)
        return;
    geo_free(t->allocator, t->triangles, t->triangles_bytes);
    geo_free(t->allocator, t->points, t->points_bytes);
    memset(t, 0, sizeof *t);
}

/* Areas are summed relative to the first point (smaller products, less
 * cancellation for map coordinates far from the origin) in long double with
 * Neumaier's compensation, so an exact tiling reports a deviation at the
 * level of the input's own rounding, not of the summation's. */
typedef struct area_sum {
    long double sum, c;
} area_sum;

static void area_add(area_sum *s, long double v)
{
    long double t = s->sum + v;
    if (fabsl(s->sum) >= fabsl(v))
        s->c += (s->sum - t) + v;
    else
        s->c += (v - t) + s->sum;
    s->sum = t;
}

static long double ring_area2(const double *xy, uint32_t start, uint32_t end, double ox, double oy)
{
    area_sum s = {0, 0};
    for (uint32_t i = start, j = end - 1; i < end; j = i++) {
        long double xj = (long double)xy[2 * j] - ox, yj = (long double)xy[2 * j + 1] - oy;
        long double xi = (long double)xy[2 * i] - ox, yi = (long double)xy[2 * i + 1] - oy;
        area_add(&s, xj * yi - xi * yj);
    }
    return s.sum + s.c;
}

double geo_polygon2d_area(const geo_polygon2d *poly)
{
    if (poly->ring_count == 0 || poly->ring_offsets[1] == 0)
        return 0;
    double ox = poly->xy[0], oy = poly->xy[1];
    area_sum s = {0, 0};
    area_add(&s, fabsl(ring_area2(poly->xy, poly->ring_offsets[0], poly->ring_offsets[1], ox, oy)));
    for (uint32_t r = 1; r < poly->ring_count; r++)
        if (poly->ring_offsets[r + 1] > poly->ring_offsets[r])
            area_add(&s, -fabsl(ring_area2(poly->xy, poly->ring_offsets[r], poly->ring_offsets[r + 1], ox, oy)));
    long double area = s.sum + s.c;
    /* holes larger than the outline (a collapsed outline) leave nothing to cover */
    return area > 0 ? (double)(area / 2) : 0;
}

static double triangles_area(const double *xy, const uint32_t *t, size_t count, double ox, double oy)
{
    area_sum s = {0, 0};
    for (size_t k = 0; k < count; k++) {
        const double *a = xy + 2 * t[3 * k], *b = xy + 2 * t[3 * k + 1], *c = xy + 2 * t[3 * k + 2];
        long double ax = (long double)a[0] - ox, ay = (long double)a[1] - oy;
        long double bx = (long double)b[0] - ox, by = (long double)b[1] - oy;
        long double cx = (long double)c[0] - ox, cy = (long double)c[1] - oy;
        area_add(&s, fabsl((bx - ax) * (cy - ay) - (by - ay) * (cx - ax)));
    }
    return (double)((s.sum + s.c) / 2);
}

double geo_polygon2d_deviation(const geo_polygon2d *poly, const geo_triangulation *t)
{
    double polygon_area = geo_polygon2d_area(poly);
    double ox = 0, oy = 0;
    if (poly->ring_count > 0 && poly->ring_offsets[1] > 0) {
        ox = poly->xy[0];
        oy = poly->xy[1];
    }
    double tri_area = triangles_area(t->points, t->triangles, t->triangle_count, ox, oy);
    if (polygon_area == 0 && tri_area == 0)
        return 0;
    return fabs((tri_area - polygon_area) / polygon_area);
}

static geo_status check_polygon(const geo_polygon2d *poly)
{
    if (!poly || !poly->ring_offsets || (poly->ring_count > 0 && !poly->xy))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "polygon: NULL arrays");
    if (poly->ring_offsets[0] != 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "polygon: ring_offsets[0] must be 0");
    for (uint32_t r = 0; r < poly->ring_count; r++)
        if (poly->ring_offsets[r + 1] < poly->ring_offsets[r])
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "polygon: ring %u has a negative size", r);
    uint32_t total = poly->ring_offsets[poly->ring_count];
    for (uint32_t i = 0; i < total; i++)
        if (!isfinite(poly->xy[2 * i]) || !isfinite(poly->xy[2 * i + 1]))
            return geo_fail(GEO_ERR_INVALID_DATA, "polygon: point %u has a non-finite coordinate", i);
    return GEO_OK;
}

geo_status geo_polygon2d_triangulate(const geo_polygon2d *poly, const geo_triangulate_options *options,
                                     geo_triangulation *out, geo_triangulate_stats *stats)
{
    geo_triangulate_options defaults = geo_triangulate_options_default();
    if (!options)
        options = &defaults;
    memset(out, 0, sizeof *out);
    const geo_allocator *a = options->allocator;
    out->allocator = a;
    geo_status status = check_polygon(poly);
    if (status)
        return status;
    double t0 = geo_cpu_seconds();
    uint32_t total = poly->ring_count ? poly->ring_offsets[poly->ring_count] : 0;
    uint64_t steiner = 0;
    if (poly->ring_count == 0) {
        /* nothing to do */
    } else if (options->method == GEO_TRIANGULATE_EAR) {
        size_t count;
        status = earcut_triangulate(poly, a, &out->triangles, &count, &out->triangles_bytes);
        if (status)
            return status;
        out->triangle_count = (uint32_t)count;
    } else if (options->method == GEO_TRIANGULATE_CDT) {
#ifdef GEO_HAVE_CGAL
        status = geo_cgal_cdt(poly->xy, poly->ring_offsets, poly->ring_count, a, &out->triangles,
                              &out->triangle_count, &out->points, &out->point_count);
        out->triangles_bytes = (size_t)out->triangle_count * 3 * sizeof(uint32_t);
        out->points_bytes = (size_t)out->point_count * 2 * sizeof(double);
        if (status)
            return status;
        steiner = out->point_count > total ? out->point_count - total : 0;
#else
        return geo_fail(GEO_ERR_UNSUPPORTED, "constrained Delaunay triangulation needs CGAL "
                                             "(built with GEO_WITH_CGAL=OFF)");
#endif
    } else if (options->method == GEO_TRIANGULATE_FAN || options->method == GEO_TRIANGULATE_VECTOR) {
        if (poly->ring_count > 1)
            return geo_fail(GEO_ERR_UNSUPPORTED, "the %s method takes no holes (use ear or cdt)",
                            geo_triangulate_method_name(options->method));
        uint32_t n = poly->ring_offsets[1];
        /* drop a closing duplicate and consecutive duplicates */
        const size_t ring_bytes = (size_t)n * sizeof(uint32_t);
        uint32_t *ring = geo_alloc(a, ring_bytes);
        if (!ring)
            return geo_fail_oom();
        uint32_t m = 0;
        for (uint32_t i = 0; i < n; i++) {
            if (m > 0 && poly->xy[2 * i] == poly->xy[2 * ring[m - 1]] &&
                poly->xy[2 * i + 1] == poly->xy[2 * ring[m - 1] + 1])
                continue;
            ring[m++] = i;
        }
        while (m > 1 && poly->xy[2 * ring[m - 1]] == poly->xy[2 * ring[0]] &&
               poly->xy[2 * ring[m - 1] + 1] == poly->xy[2 * ring[0] + 1])
            m--;
        /* counter-clockwise order */
        if (m >= 3) {
            double area = 0;
            for (uint32_t i = 0; i < m; i++) {
                uint32_t a = ring[i], b = ring[(i + 1) % m];
                area += poly->xy[2 * a] * poly->xy[2 * b + 1] - poly->xy[2 * b] * poly->xy[2 * a + 1];
            }
            if (area < 0)
                for (uint32_t i = 0; i < m / 2; i++) {
                    uint32_t tmp = ring[i];
                    ring[i] = ring[m - 1 - i];
                    ring[m - 1 - i] = tmp;
                }
        }
        point_list pts = {.allocator = a};
        pts.xy = geo_alloc(a, ((size_t)total + 16) * 2 * sizeof(double));
        if (!pts.xy) {
            geo_free(a, ring, ring_bytes);
            return geo_fail_oom();
        }
        pts.cap = (size_t)total + 16;
        memcpy(pts.xy, poly->xy, (size_t)total * 2 * sizeof(double));
        pts.n = total;
        index_list tris = {.allocator = a};
        if (m >= 3) {
            if (options->method == GEO_TRIANGULATE_FAN)
                status = fan_emit(pts.xy, ring, m, &tris) ? GEO_OK : geo_fail_oom();
            else
                status = vector_triangulate(&pts, ring, m, &tris, &steiner);
        }
        geo_free(a, ring, ring_bytes);
        if (status) {
            geo_free(a, pts.xy, pts.cap * 2 * sizeof(double));
            geo_free(a, tris.v, tris.cap * sizeof(uint32_t));
            return status;
        }
        out->triangles = tris.v;
        out->triangles_bytes = tris.cap * sizeof(uint32_t);
        out->triangle_count = (uint32_t)(tris.n / 3);
        out->points = pts.xy;
        out->points_bytes = pts.cap * 2 * sizeof(double);
        out->point_count = (uint32_t)pts.n;
    } else {
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "unknown triangulation method %d", (int)options->method);
    }
    if (!out->points) {
        out->points_bytes = (size_t)total * 2 * sizeof(double);
        out->points = geo_alloc(a, out->points_bytes);
        if (!out->points) {
            geo_triangulation_free(out);
            return geo_fail_oom();
        }
        memcpy(out->points, poly->xy, (size_t)total * 2 * sizeof(double));
        out->point_count = total;
    }
    double t1 = geo_cpu_seconds();
    if (stats) {
        memset(stats, 0, sizeof *stats);
        stats->polygons = 1;
        stats->triangles = out->triangle_count;
        stats->steiner_points = steiner;
        /* the same sums as geo_polygon2d_deviation, each taken once */
        double before = geo_polygon2d_area(poly);
        double after = triangles_area(out->points, out->triangles, out->triangle_count,
                                      total && poly->ring_offsets[1] ? poly->xy[0] : 0,
                                      total && poly->ring_offsets[1] ? poly->xy[1] : 0);
        stats->area_before = before;
        stats->area_after = after;
        stats->deviation = before == 0 && after == 0 ? 0 : fabs((after - before) / before);
        stats->degenerate = out->triangle_count == 0 ? 1 : 0;
        stats->seconds = t1 - t0;
    }
    return GEO_OK;
}

/* ---- JSON rings ---------------------------------------------------------- */

typedef struct json_cursor {
    const char *p, *end, *start;
    const char *name;
} json_cursor;

static unsigned json_line(const json_cursor *c)
{
    unsigned line = 1;
    for (const char *q = c->start; q < c->p; q++)
        line += *q == '\n';
    return line;
}

static void json_skip(json_cursor *c)
{
    while (c->p < c->end && (*c->p == ' ' || *c->p == '\t' || *c->p == '\n' || *c->p == '\r'))
        c->p++;
}

static bool json_peek(json_cursor *c, char ch)
{
    json_skip(c);
    return c->p < c->end && *c->p == ch;
}

static geo_status json_expect(json_cursor *c, char ch, const char *what)
{
    json_skip(c);
    if (c->p >= c->end || *c->p != ch)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: expected '%c' (%s)", c->name, json_line(c), ch, what);
    c->p++;
    return GEO_OK;
}

/* Opens an array: takes its '[' and, when the array is empty, its ']' too. */
static geo_status json_array_begin(json_cursor *c, const char *what, bool *more)
{
    geo_status s = json_expect(c, '[', what);
    *more = !s && !json_peek(c, ']');
    if (!s && !*more)
        c->p++;
    return s;
}

/* After an element: takes the ',' before the next one, or else the closing ']'. */
static geo_status json_array_next(json_cursor *c, const char *end_what, bool *more)
{
    *more = json_peek(c, ',');
    if (!*more)
        return json_expect(c, ']', end_what);
    c->p++;
    return GEO_OK;
}

/* A point [x, y]; coordinates past the second are read and ignored. */
static geo_status json_point(json_cursor *c, double v[2])
{
    geo_status s = json_expect(c, '[', "a point [x, y]");
    if (s)
        return s;
    v[0] = v[1] = 0;
    int k = 0;
    for (bool more = true; more; k++) {
        json_skip(c);
        double value;
        const char *next;
        if (!geo_parse_double(c->p, c->end, &value, &next))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: expected a finite number", c->name, json_line(c));
        c->p = next;
        if (k < 2)
            v[k] = value;
        if ((s = json_array_next(c, "end of point", &more)))
            return s;
    }
    if (k < 2)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: a point needs two coordinates", c->name, json_line(c));
    return GEO_OK;
}

geo_status geo_polygon2d_parse_json(const char *text, size_t size, const char *name, double **xy_out,
                                    uint32_t **offsets_out, uint32_t *ring_count_out)
{
    json_cursor c = {text, text + size, text, name ? name : "polygon"};
    point_list pts = {0};
    index_list offsets = {0};
    geo_status s;
    *xy_out = NULL;
    *offsets_out = NULL;
    *ring_count_out = 0;
    if (!list_push(&offsets, 0))
        return geo_fail_oom();
    bool more_rings, more_points;
    if ((s = json_array_begin(&c, "an array of rings", &more_rings)))
        goto fail;
    while (more_rings) {
        if ((s = json_array_begin(&c, "a ring: an array of [x, y] points", &more_points)))
            goto fail;
        while (more_points) {
            double v[2];
            if ((s = json_point(&c, v)))
                goto fail;
            if (pts.n >= UINT32_MAX / 2) {
                s = geo_fail(GEO_ERR_LIMIT, "%s: too many points", c.name);
                goto fail;
            }
            uint32_t idx;
            if (!points_push(&pts, v[0], v[1], &idx)) {
                s = geo_fail_oom();
                goto fail;
            }
            if ((s = json_array_next(&c, "end of ring", &more_points)))
                goto fail;
        }
        if (!list_push(&offsets, (uint32_t)pts.n)) {
            s = geo_fail_oom();
            goto fail;
        }
        if ((s = json_array_next(&c, "end of the ring list", &more_rings)))
            goto fail;
    }
    json_skip(&c);
    if (c.p != c.end) {
        s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: unexpected text after the ring list", c.name, json_line(&c));
        goto fail;
    }
    if (!pts.xy && !(pts.xy = malloc(2 * sizeof(double)))) {
        s = geo_fail_oom();
        goto fail;
    }
    *xy_out = pts.xy;
    *offsets_out = offsets.v;
    *ring_count_out = (uint32_t)(offsets.n - 1);
    return GEO_OK;
fail:
    free(pts.xy);
    free(offsets.v);
    return s;
}

/* ---- mesh faces ---------------------------------------------------------- */

/* Twice the vector area of a face (Newell's sum, taken about its first
 * corner so that models far from the origin keep their digits): its length
 * is twice the area of the face's projection on its best plane, which is
 * the face's area when it is planar. */
static void face_vector_area2(const float *positions, const uint32_t *corners, uint32_t n, double out[3])
{
    const float *o = positions + 3 * (size_t)corners[0];
    out[0] = out[1] = out[2] = 0;
    for (uint32_t i = 1; i + 1 < n; i++) {
        const float *p = positions + 3 * (size_t)corners[i], *q = positions + 3 * (size_t)corners[i + 1];
        double a[3] = {(double)p[0] - o[0], (double)p[1] - o[1], (double)p[2] - o[2]};
        double b[3] = {(double)q[0] - o[0], (double)q[1] - o[1], (double)q[2] - o[2]};
        double c[3];
        geo_d3_cross(a, b, c);
        for (int k = 0; k < 3; k++)
            out[k] += c[k];
    }
}

geo_status geo_mesh_triangulate(geo_mesh *mesh, const geo_triangulate_options *options,
                                geo_triangulate_stats *stats)
{
    geo_triangulate_options defaults = geo_triangulate_options_default();
    if (!options)
        options = &defaults;
    geo_triangulate_stats st;
    memset(&st, 0, sizeof st);
    geo_status s = geo_mesh_check(mesh);
    if (s)
        return s;
    double t0 = geo_cpu_seconds();
    double surface_after = 0, nonplanar_area = 0, nonplanar_surface = 0;
    double eps = geo_plane_tolerance(geo_mesh_diagonal(mesh));
    uint32_t old_faces = mesh->face_count;
    uint32_t old_index_count = mesh->face_offsets[old_faces];
    const geo_allocator *a = mesh->allocator;
    /* the faces' 2D triangulations use the mesh's allocator too */
    geo_triangulate_options face_options = *options;
    face_options.allocator = a;
    options = &face_options;
    const size_t face_bytes = ((size_t)old_faces + 1) * sizeof(uint32_t);
    const size_t index_bytes = ((size_t)old_index_count + 1) * sizeof(uint32_t);
    const bool had_materials = mesh->face_materials, had_smoothing = mesh->face_smoothing;
    uint32_t *old_offsets = geo_alloc(a, face_bytes);
    uint32_t *old_indices = geo_alloc(a, index_bytes);
    uint32_t *old_materials = had_materials ? geo_alloc(a, face_bytes) : NULL;
    uint32_t *old_smoothing = had_smoothing ? geo_alloc(a, face_bytes) : NULL;
    uint32_t *face_map = geo_alloc(a, face_bytes);
    index_list tris = {.allocator = a};
    point_list ring2d = {.allocator = a};
    uint32_t ring_offsets[2] = {0, 0};
    if (!old_offsets || !old_indices || !face_map || (mesh->face_materials && !old_materials) ||
        (mesh->face_smoothing && !old_smoothing)) {
        s = geo_fail_oom();
        goto done;
    }
    memcpy(old_offsets, mesh->face_offsets, ((size_t)old_faces + 1) * sizeof(uint32_t));
    memcpy(old_indices, mesh->indices, (size_t)old_index_count * sizeof(uint32_t));
    if (old_materials)
        memcpy(old_materials, mesh->face_materials, (size_t)old_faces * sizeof(uint32_t));
    if (old_smoothing)
        memcpy(old_smoothing, mesh->face_smoothing, (size_t)old_faces * sizeof(uint32_t));
    uint32_t groups = mesh->group_count;
    mesh->group_count = 0; /* so add_faces leaves the ranges alone; rebuilt below */
    mesh->face_count = 0;
    for (uint32_t f = 0; f < old_faces; f++) {
        face_map[f] = mesh->face_count;
        const uint32_t *corners = old_indices + old_offsets[f];
        uint32_t n = old_offsets[f + 1] - old_offsets[f];
        tris.n = 0;
        double normal2[3];
        face_vector_area2(mesh->positions, corners, n, normal2);
        double face_area = geo_d3_length(normal2) / 2;
        st.area_before += face_area;
        if (n == 3) {
            if (!list_push(&tris, corners[0]) || !list_push(&tris, corners[1]) || !list_push(&tris, corners[2])) {
                s = geo_fail_oom();
                goto restore;
            }
            st.area_after += face_area;
            surface_after += face_area;
        } else {
            geo_plane plane;
            if (geo_plane_from_polygon(mesh->positions, corners, n, &plane) != GEO_OK) {
                st.degenerate++;
                continue;
            }
            st.polygons++;
            double worst = 0;
            for (uint32_t i = 0; i < n; i++) {
                const float *p = mesh->positions + 3 * (size_t)corners[i];
                double q[3] = {p[0], p[1], p[2]};
                worst = fmax(worst, fabs(geo_plane_distance(&plane, q)));
            }
            if (worst > eps) {
                st.nonplanar++;
                nonplanar_area += face_area;
            }
            /* project on the dominant plane, keeping the winding */
            int axis = 0;
            for (int k = 1; k < 3; k++)
                if (fabs(plane.n[k]) > fabs(plane.n[axis]))
                    axis = k;
            int u = (axis + 1) % 3, v = (axis + 2) % 3;
            if (plane.n[axis] < 0) {
                int tmp = u;
                u = v;
                v = tmp;
            }
            /* A planar face keeps its exact float coordinates on the dominant
             * plane. A bent face goes on its own best plane instead: the
             * dominant plane's view of it is skewed by how far each corner is
             * off that plane, and can fold (a strongly bent quad may even
             * cross itself there). t1, t2, n is a right-handed frame, so the
             * winding is kept. */
            bool bent = worst > eps;
            double origin[3] = {0, 0, 0}, t1[3] = {0, 0, 0}, t2[3] = {0, 0, 0};
            if (bent) {
                const double *nn = plane.n;
                int least = 0;
                for (int k = 1; k < 3; k++)
                    if (fabs(nn[k]) < fabs(nn[least]))
                        least = k;
                double e[3] = {0, 0, 0};
                e[least] = 1;
                geo_d3_cross(nn, e, t1);
                double len = geo_d3_length(t1);
                for (int k = 0; k < 3; k++)
                    t1[k] /= len;
                geo_d3_cross(nn, t1, t2);
                const float *o = mesh->positions + 3 * (size_t)corners[0];
                for (int k = 0; k < 3; k++)
                    origin[k] = o[k];
            }
            ring2d.n = 0;
            for (uint32_t i = 0; i < n; i++) {
                const float *p = mesh->positions + 3 * (size_t)corners[i];
                double pu = p[u], pv = p[v];
                if (bent) {
                    double d[3] = {p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]};
                    pu = d[0] * t1[0] + d[1] * t1[1] + d[2] * t1[2];
                    pv = d[0] * t2[0] + d[1] * t2[1] + d[2] * t2[2];
                }
                uint32_t idx;
                if (!points_push(&ring2d, pu, pv, &idx)) {
                    s = geo_fail_oom();
                    goto restore;
                }
            }
            ring_offsets[1] = n;
            geo_polygon2d poly = {ring2d.xy, ring_offsets, 1};
            geo_triangulation t;
            geo_triangulate_stats fst;
            s = geo_polygon2d_triangulate(&poly, options, &t, &fst);
            if (s == GEO_ERR_INVALID_DATA && options->method == GEO_TRIANGULATE_VECTOR) {
                /* the vector method takes simple polygons only; a face that
                 * crosses itself (in its plane) is ear-clipped, and counted */
                geo_triangulate_options ear = {.method = GEO_TRIANGULATE_EAR, .allocator = a};
                s = geo_polygon2d_triangulate(&poly, &ear, &t, &fst);
                st.fallbacks++;
            }
            if (s)
                goto restore;
            if (t.triangle_count == 0) {
                st.degenerate++;
                geo_triangulation_free(&t);
                continue;
            }
            /* points added by the method become new vertices on the face's
             * plane, with the attributes of the nearest corner */
            uint32_t first_new = 0;
            if (t.point_count > n) {
                s = geo_mesh_add_vertices(mesh, t.point_count - n, &first_new);
                if (s) {
                    geo_triangulation_free(&t);
                    goto restore;
                }
                st.steiner_points += t.point_count - n;
                for (uint32_t k = n; k < t.point_count; k++) {
                    double pu = t.points[2 * k], pv = t.points[2 * k + 1];
                    uint32_t nearest = 0;
                    double best = INFINITY;
                    for (uint32_t i = 0; i < n; i++) {
                        double du = ring2d.xy[2 * i] - pu, dv = ring2d.xy[2 * i + 1] - pv;
                        if (du * du + dv * dv < best) {
                            best = du * du + dv * dv;
                            nearest = i;
                        }
                    }
                    uint32_t vtx = first_new + (k - n), src = corners[nearest];
                    float *dst = mesh->positions + 3 * (size_t)vtx;
                    if (bent) {
                        double q[3];
                        for (int c = 0; c < 3; c++)
                            q[c] = origin[c] + pu * t1[c] + pv * t2[c];
                        double off = geo_plane_distance(&plane, q);
                        for (int c = 0; c < 3; c++)
                            dst[c] = (float)(q[c] - off * plane.n[c]);
                    } else {
                        dst[u] = (float)pu;
                        dst[v] = (float)pv;
                        dst[axis] = (float)(-(plane.d + plane.n[u] * pu + plane.n[v] * pv) / plane.n[axis]);
                    }
                    if (mesh->normals)
                        memcpy(mesh->normals + 3 * (size_t)vtx, mesh->normals + 3 * (size_t)src, 3 * sizeof(float));
                    if (mesh->uvs)
                        memcpy(mesh->uvs + 2 * (size_t)vtx, mesh->uvs + 2 * (size_t)src, 2 * sizeof(float));
                    if (mesh->colors)
                        memcpy(mesh->colors + 4 * (size_t)vtx, mesh->colors + 4 * (size_t)src, 4 * sizeof(float));
                    if (mesh->vertex_origin)
                        mesh->vertex_origin[vtx] = mesh->vertex_origin[src];
                }
            }
            for (uint32_t k = 0; k < 3 * t.triangle_count; k++) {
                uint32_t p = t.triangles[k];
                if (!list_push(&tris, p < n ? corners[p] : first_new + (p - n))) {
                    geo_triangulation_free(&t);
                    s = geo_fail_oom();
                    goto restore;
                }
            }
            geo_triangulation_free(&t);
            /* each triangle measured on the face's plane (what a triangulation
             * must cover exactly) and in space (what the surface becomes) */
            double scale = face_area > 0 ? 1 / (2 * face_area) : 0;
            double unit[3] = {normal2[0] * scale, normal2[1] * scale, normal2[2] * scale};
            for (size_t k = 0; k < tris.n; k += 3) {
                double cross[3];
                face_vector_area2(mesh->positions, tris.v + k, 3, cross);
                double planar = fabs(geo_d3_dot(cross, unit)) / 2;
                double spatial = geo_d3_length(cross) / 2;
                st.area_after += planar;
                surface_after += spatial;
                if (worst > eps)
                    nonplanar_surface += spatial;
            }
        }
        uint32_t count = (uint32_t)(tris.n / 3);
        uint32_t first = mesh->face_count;
        s = geo_mesh_add_faces(mesh, tris.v, count, 3);
        if (s)
            goto restore;
        for (uint32_t k = first; k < mesh->face_count; k++) {
            if (old_materials)
                mesh->face_materials[k] = old_materials[f];
            if (old_smoothing)
                mesh->face_smoothing[k] = old_smoothing[f];
        }
    }
    face_map[old_faces] = mesh->face_count;
    mesh->group_count = groups;
    for (uint32_t g = 0; g < groups; g++) {
        geo_group *gr = &mesh->groups[g];
        uint32_t a = gr->first_face > old_faces ? old_faces : gr->first_face;
        uint32_t b = a + gr->face_count > old_faces ? old_faces : a + gr->face_count;
        gr->first_face = face_map[a];
        gr->face_count = face_map[b] - face_map[a];
    }
    st.triangles = mesh->face_count;
    st.surface_area_after = surface_after;
    st.nonplanar_area = nonplanar_area;
    st.nonplanar_surface_area = nonplanar_surface;
    st.deviation = st.area_before > 0 ? fabs(st.area_after - st.area_before) / st.area_before
                                      : (st.area_after > 0 ? 1.0 : 0.0);
    st.seconds = geo_cpu_seconds() - t0;
    if (stats)
        *stats = st;
    s = GEO_OK;
    goto done;
restore:
    /* put the original faces back so a failure leaves the mesh as it was */
    {
        geo_status keep = s;
        char message[1024];
        strncpy(message, geo_last_error(), sizeof message - 1);
        message[sizeof message - 1] = 0;
        mesh->face_count = 0;
        for (uint32_t f = 0; f < old_faces; f++) {
            if (geo_mesh_add_face(mesh, old_indices + old_offsets[f], old_offsets[f + 1] - old_offsets[f]))
                break;
            if (old_materials)
                mesh->face_materials[f] = old_materials[f];
            if (old_smoothing)
                mesh->face_smoothing[f] = old_smoothing[f];
        }
        mesh->group_count = groups;
        s = geo_fail(keep, "%s", message);
    }
done:
    geo_free(a, old_offsets, face_bytes);
    geo_free(a, old_indices, index_bytes);
    geo_free(a, old_materials, face_bytes);
    geo_free(a, old_smoothing, face_bytes);
    geo_free(a, face_map, face_bytes);
    geo_free(a, tris.v, tris.cap * sizeof *tris.v);
    geo_free(a, ring2d.xy, ring2d.cap * 2 * sizeof *ring2d.xy);
    return s;
}
