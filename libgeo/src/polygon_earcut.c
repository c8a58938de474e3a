/* Ear clipping (earcut's algorithm): the "ear" method of
 * geo_polygon2d_triangulate, holes included. This follows earcut 3.2
 * (Mapbox, ISC licence) step for step, so that the triangles match the
 * reference implementation's on its own fixtures. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/growable.h"
#include "internal/polygon.h"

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
    uint32_t count;
    size_t capacity;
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
    /* ear tests and diagonal tries so far, and the limit past which the
     * caller would rather use another method (0: none). Spirals and combs
     * have ears only at their tips, so every clip can cost a lap of the
     * ring: the budget keeps such input from going quadratic. The points
     * the ear tests look at count too (GEO_EARCUT_SCAN_FACTOR of them per
     * unit of budget): on a star of random radii every ear's box holds a
     * long run of the z-order, so few ear tests can cost O(n^2). */
    uint64_t work, budget, scanned;
    bool exhausted;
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
        geo_free(a, c->strips[s].blocks, c->strips[s].capacity * sizeof *c->strips[s].blocks);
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
        if (!geo_grow(c->allocator, (void **)&st->blocks, &st->capacity, (size_t)st->count + 1, sizeof *st->blocks,
                      16)) {
            c->failed = true;
            return;
        }
        st->blocks[st->count++] = index;
    }
}

static void ec_emit(ec_ctx *c, const ec_node *a, const ec_node *b, const ec_node *d)
{
    if (!geo_grow(c->allocator, (void **)&c->tris, &c->tri_capacity, c->tri_count + 1, 3 * sizeof(uint32_t), 64)) {
        c->failed = true;
        return;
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
static bool ec_is_ear_hashed(ec_ctx *ctx, ec_node *ear)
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
        ctx->scanned++;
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
        ctx->scanned++;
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
            ctx->scanned++;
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
    if (!geo_grow(c->allocator, (void **)&c->stack, &c->stack_capacity, c->stack_count + 1, sizeof *c->stack, 16)) {
        c->failed = true;
        return;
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
            if (c->budget && ++c->work > c->budget) {
                c->exhausted = true;
                return;
            }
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
    while (c->stack_count > 0 && !c->failed && !c->exhausted) {
        ec_node *ear = c->stack[--c->stack_count];
        if (!ear)
            continue;
        if (c->inv_size != 0)
            ec_index_curve(c, ear);
        ec_node *stop = ear;
        bool cured = false;
        while (ear->prev != ear->next && !c->failed) {
            if (c->budget && (++c->work > c->budget || c->scanned / GEO_EARCUT_SCAN_FACTOR > c->budget)) {
                c->exhausted = true;
                break;
            }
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
        if (!geo_grow(c->allocator, (void **)&c->groups, &c->group_capacity, group + 1, sizeof *c->groups, 16)) {
            c->failed = true;
            return;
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
    if (!geo_grow(c->allocator, (void **)&c->cand, &c->cand_capacity, *count + 1, sizeof *c->cand, 64)) {
        c->failed = true;
        return false;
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

geo_status geo_earcut_triangulate(const geo_polygon2d *poly, const geo_allocator *allocator, uint64_t budget,
                                  uint32_t **tris, size_t *tri_count, size_t *tri_bytes, bool *exhausted)
{
    ec_ctx c;
    memset(&c, 0, sizeof c);
    c.allocator = allocator;
    c.budget = budget;
    *exhausted = false;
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
    if (c.exhausted) {
        geo_free(allocator, c.tris, c.tri_capacity * 3 * sizeof(uint32_t));
        *exhausted = true;
        return GEO_OK;
    }
    *tris = c.tris;
    *tri_count = c.tri_count;
    *tri_bytes = c.tri_capacity * 3 * sizeof(uint32_t);
    return GEO_OK;
}
