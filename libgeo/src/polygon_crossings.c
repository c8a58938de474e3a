/* Rings that cross themselves or each other, found by a plane sweep over
 * the ring segments (Shamos and Hoey 1976) with exact orientation tests:
 * O(n log n) for any layout of the segments, where pairing segments by
 * the cells of a grid degrades on long edges packed close together.
 *
 * The sweep keeps the segments that meet a vertical line ordered bottom to
 * top (a skip list) and tests the pairs that become neighbours; the first
 * crossing in sweep order is always found before the line passes it. Each
 * crossing found is told on the later of its two rings (on the ring itself
 * when it crosses itself), and that ring then leaves the sweep: every ring
 * is told at most once and the sweep stays O(n log n) whatever the number
 * of crossings, where reporting all of them could be quadratic (a polygon
 * of random points crosses itself about n^2/10 times). */
#include <math.h>
#include <string.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/growable.h"
#include "internal/polygon.h"
#include "internal/sort.h"

enum { SWEEP_LEVELS = 12 }; /* a quarter of the nodes reach each next level: 4^12 segments */
#define SWEEP_NIL UINT32_MAX

typedef struct sweep_event {
    double x, y;
    uint32_t code; /* segment << 1, | 1 at its right end */
} sweep_event;

typedef struct sweep {
    geo_ring_index *ix;
    const geo_allocator *a;
    uint32_t n;             /* segments; node n is the head of the list */
    uint32_t *left, *right; /* point indices of each segment's ends, left first (by x, then y) */
    uint32_t *offset;       /* where a node's links start in next and prev */
    uint8_t *height;
    uint32_t *next, *prev; /* links, SWEEP_NIL past the ends */
    uint8_t *active;       /* the segment is in the list */
    uint8_t *gone;         /* per ring: told, so its segments left the sweep */
    uint32_t *ring_first;  /* the first segment of each ring (segments are stored ring by ring) */
    uint32_t *pairs;       /* pairs waiting for a test */
    size_t pair_count, pair_cap;
    uint32_t *run; /* the segments through the event point */
    size_t run_count, run_cap;
    size_t left_bytes, offset_bytes, height_bytes, link_bytes, flag_bytes, gone_bytes, first_bytes;
} sweep;

/* p strictly between a and b, given that it is on their line */
static bool strictly_between(const double *a, const double *b, const double *p)
{
    if ((p[0] == a[0] && p[1] == a[1]) || (p[0] == b[0] && p[1] == b[1]))
        return false;
    return fmin(a[0], b[0]) <= p[0] && p[0] <= fmax(a[0], b[0]) && fmin(a[1], b[1]) <= p[1] &&
           p[1] <= fmax(a[1], b[1]);
}

/* The ring point before point i that is not at its position (i itself
 * when the whole ring is one point). */
static uint32_t prev_distinct(const geo_ring_index *ix, uint32_t ring, uint32_t i)
{
    uint32_t s = ix->ring_offsets[ring], e = ix->ring_offsets[ring + 1];
    const double *p = ix->xy + 2 * (size_t)i;
    uint32_t k = i;
    for (uint32_t step = 0; step < e - s; step++) {
        k = k > s ? k - 1 : e - 1;
        const double *q = ix->xy + 2 * (size_t)k;
        if (q[0] != p[0] || q[1] != p[1])
            return k;
    }
    return i;
}

/* Whether segments s and t cross: their interiors meet at one point, or a
 * corner of one lies inside the other and its ring passes from one side
 * to the other there. Touching (a shared corner, a corner on an edge the
 * ring then leaves on the same side, edges along each other) is allowed:
 * earcut's inputs use it for holes touching the outline or each other. */
static bool segments_cross(const geo_ring_index *ix, uint32_t s, uint32_t t)
{
    const double *p = geo_ring_seg_a(ix, s), *q = geo_ring_seg_b(ix, s), *r = geo_ring_seg_a(ix, t), *u = geo_ring_seg_b(ix, t);
    int o1 = geo_orient2d_sign(p, q, r), o2 = geo_orient2d_sign(p, q, u);
    int o3 = geo_orient2d_sign(r, u, p), o4 = geo_orient2d_sign(r, u, q);
    if (o1 * o2 < 0 && o3 * o4 < 0)
        return true;
    /* the ring of t passes through segment s at t's first corner */
    if (o1 == 0 && o2 != 0 && strictly_between(p, q, r)) {
        uint32_t k = prev_distinct(ix, ix->seg_ring[t], ix->seg_start[t]);
        if (geo_orient2d_sign(p, q, ix->xy + 2 * (size_t)k) * o2 < 0)
            return true;
    }
    if (o3 == 0 && o4 != 0 && strictly_between(r, u, p)) {
        uint32_t k = prev_distinct(ix, ix->seg_ring[s], ix->seg_start[s]);
        if (geo_orient2d_sign(r, u, ix->xy + 2 * (size_t)k) * o4 < 0)
            return true;
    }
    return false;
}

static uint32_t edge_of(const geo_ring_index *ix, uint32_t s)
{
    return ix->seg_start[s] - ix->ring_offsets[ix->seg_ring[s]];
}

static void note_crossing(geo_ring_index *ix, uint32_t s, uint32_t t)
{
    uint32_t rs = ix->seg_ring[s], rt = ix->seg_ring[t];
    uint32_t es = edge_of(ix, s), et = edge_of(ix, t);
    if (rs == rt) {
        geo_ring_report *rep = &ix->rings[rs];
        uint32_t e = es < et ? es : et, f = es < et ? et : es;
        if (!rep->crosses_itself || e < rep->self_edge || (e == rep->self_edge && f < rep->self_other_edge)) {
            rep->crosses_itself = true;
            rep->self_edge = e;
            rep->self_other_edge = f;
        }
        return;
    }
    /* told on the later ring, against the earliest ring it crosses */
    if (rs < rt) {
        uint32_t x = rs;
        rs = rt, rt = x;
        x = es;
        es = et, et = x;
    }
    geo_ring_report *rep = &ix->rings[rs];
    if (!rep->crosses_ring || rt < rep->cross_ring ||
        (rt == rep->cross_ring && (es < rep->cross_edge || (es == rep->cross_edge && et < rep->cross_other_edge)))) {
        rep->crosses_ring = true;
        rep->cross_ring = rt;
        rep->cross_edge = es;
        rep->cross_other_edge = et;
    }
    ix->rings[rt].crossed = true;
}

static const double *pt(const sweep *w, uint32_t i)
{
    return w->ix->xy + 2 * (size_t)i;
}

static bool lex_less(const double *p, const double *q)
{
    return p[0] < q[0] || (p[0] == q[0] && p[1] < q[1]);
}

/* Which side of b's line a lies on, for a starting at or after b's left
 * end while both meet the sweep line: its left end, or where that is on
 * b's line its right end; a collinear pair in segment order. */
static int side_of(const sweep *w, uint32_t a, uint32_t b)
{
    const double *bl = pt(w, w->left[b]), *br = pt(w, w->right[b]);
    int o = geo_orient2d_sign(bl, br, pt(w, w->left[a]));
    if (o == 0)
        o = geo_orient2d_sign(bl, br, pt(w, w->right[a]));
    if (o == 0)
        o = a < b ? -1 : 1;
    return o;
}

/* < 0 when a lies below b on the sweep line */
static int compare(const sweep *w, uint32_t a, uint32_t b)
{
    if (a == b)
        return 0;
    if (lex_less(pt(w, w->left[a]), pt(w, w->left[b])))
        return -side_of(w, b, a);
    return side_of(w, a, b);
}

#define NEXT(w, node, lv) ((w)->next[(w)->offset[node] + (lv)])
#define PREV(w, node, lv) ((w)->prev[(w)->offset[node] + (lv)])

static bool push_pair(sweep *w, uint32_t s, uint32_t t)
{
    if (s == SWEEP_NIL || t == SWEEP_NIL || s == w->n || t == w->n)
        return true;
    if (!geo_grow(w->a, (void **)&w->pairs, &w->pair_cap, w->pair_count + 2, sizeof *w->pairs, 64))
        return false;
    w->pairs[w->pair_count++] = s;
    w->pairs[w->pair_count++] = t;
    return true;
}

static bool unlink_segment(sweep *w, uint32_t s)
{
    for (uint32_t lv = 0; lv < w->height[s]; lv++) {
        uint32_t p = PREV(w, s, lv), q = NEXT(w, s, lv);
        NEXT(w, p, lv) = q;
        if (q != SWEEP_NIL)
            PREV(w, q, lv) = p;
    }
    w->active[s] = 0;
    return push_pair(w, PREV(w, s, 0), NEXT(w, s, 0));
}

static bool insert_segment(sweep *w, uint32_t s)
{
    uint32_t x = w->n;
    for (int lv = SWEEP_LEVELS - 1; lv >= 0; lv--) {
        for (uint32_t y = NEXT(w, x, lv); y != SWEEP_NIL && compare(w, y, s) < 0; y = NEXT(w, x, lv))
            x = y;
        if ((uint32_t)lv < w->height[s]) {
            uint32_t y = NEXT(w, x, lv);
            NEXT(w, s, lv) = y;
            PREV(w, s, lv) = x;
            NEXT(w, x, lv) = s;
            if (y != SWEEP_NIL)
                PREV(w, y, lv) = s;
        }
    }
    w->active[s] = 1;
    return push_pair(w, PREV(w, s, 0), s) && push_pair(w, s, NEXT(w, s, 0));
}

/* A crossing told takes the ring it is told on out of the sweep. */
static bool remove_ring(sweep *w, uint32_t r)
{
    w->gone[r] = 1;
    for (uint32_t s = w->ring_first[r]; s < w->ring_first[r + 1]; s++)
        if (w->active[s] && !unlink_segment(w, s))
            return false;
    return true;
}

static bool test_pair(sweep *w, uint32_t s, uint32_t t)
{
    geo_ring_index *ix = w->ix;
    if (s == t || w->gone[ix->seg_ring[s]] || w->gone[ix->seg_ring[t]])
        return true;
    if (!segments_cross(ix, s, t))
        return true;
    note_crossing(ix, s, t);
    uint32_t rs = ix->seg_ring[s], rt = ix->seg_ring[t];
    return remove_ring(w, rs > rt ? rs : rt);
}

static bool test_pending(sweep *w)
{
    while (w->pair_count) {
        uint32_t t = w->pairs[--w->pair_count], s = w->pairs[--w->pair_count];
        if (!test_pair(w, s, t))
            return false;
    }
    return true;
}

/* The segments in the list that contain p, bottom to top (they follow
 * each other: below them p is above every segment, above them below). */
static bool find_run(sweep *w, const double *p)
{
    uint32_t x = w->n;
    for (int lv = SWEEP_LEVELS - 1; lv >= 0; lv--)
        for (uint32_t y = NEXT(w, x, lv);
             y != SWEEP_NIL && geo_orient2d_sign(pt(w, w->left[y]), pt(w, w->right[y]), p) > 0; y = NEXT(w, x, lv))
            x = y;
    w->run_count = 0;
    for (uint32_t y = NEXT(w, x, 0);
         y != SWEEP_NIL && geo_orient2d_sign(pt(w, w->left[y]), pt(w, w->right[y]), p) == 0; y = NEXT(w, y, 0)) {
        if (!geo_grow(w->a, (void **)&w->run, &w->run_cap, w->run_count + 1, sizeof *w->run, 16))
            return false;
        w->run[w->run_count++] = y;
    }
    return true;
}

static int event_order(const void *pa, const void *pb)
{
    const sweep_event *a = pa, *b = pb;
    if (a->x != b->x)
        return a->x < b->x ? -1 : 1;
    if (a->y != b->y)
        return a->y < b->y ? -1 : 1;
    return (a->code > b->code) - (a->code < b->code);
}

/* The events at one point: the segments through it tested against the
 * ring corners there (a ring may cross a segment at a corner on it), then
 * the segments that end there leave the list and those that start there
 * join it, each change testing the new neighbours. */
static bool sweep_point(sweep *w, const sweep_event *ev, size_t count)
{
    const geo_ring_index *ix = w->ix;
    const double p[2] = {ev[0].x, ev[0].y};
    if (!find_run(w, p))
        return false;
    for (size_t k = 0; k < count; k++) {
        uint32_t s = ev[k].code >> 1;
        const double *corner = geo_ring_seg_a(ix, s);
        if (corner[0] != p[0] || corner[1] != p[1])
            continue;
        for (size_t m = 0; m < w->run_count; m++)
            if (!push_pair(w, w->run[m], s))
                return false;
    }
    for (size_t m = 0; m + 1 < w->run_count; m++)
        if (!push_pair(w, w->run[m], w->run[m + 1]))
            return false;
    if (!test_pending(w))
        return false;
    for (size_t k = 0; k < count; k++) {
        uint32_t s = ev[k].code >> 1;
        if ((ev[k].code & 1) && w->active[s] && !(unlink_segment(w, s) && test_pending(w)))
            return false;
    }
    for (size_t k = 0; k < count; k++) {
        uint32_t s = ev[k].code >> 1;
        if (!(ev[k].code & 1) && !w->gone[ix->seg_ring[s]] && !(insert_segment(w, s) && test_pending(w)))
            return false;
    }
    return true;
}

static void sweep_free(sweep *w)
{
    const geo_allocator *a = w->a;
    geo_free(a, w->left, w->left_bytes);
    geo_free(a, w->right, w->left_bytes);
    geo_free(a, w->offset, w->offset_bytes);
    geo_free(a, w->height, w->height_bytes);
    geo_free(a, w->next, w->link_bytes);
    geo_free(a, w->prev, w->link_bytes);
    geo_free(a, w->active, w->flag_bytes);
    geo_free(a, w->gone, w->gone_bytes);
    geo_free(a, w->ring_first, w->first_bytes);
    geo_free(a, w->pairs, w->pair_cap * sizeof *w->pairs);
    geo_free(a, w->run, w->run_cap * sizeof *w->run);
}

/* The list's nodes: the head at full height, each segment at a height
 * drawn from a fixed sequence (the same input sweeps the same way). */
static bool sweep_nodes(sweep *w)
{
    uint32_t n = w->n, state = 0x9e3779b9u;
    size_t links = SWEEP_LEVELS;
    for (uint32_t s = 0; s < n; s++) {
        uint8_t h = 1;
        for (;;) {
            state ^= state << 13, state ^= state >> 17, state ^= state << 5;
            if (h == SWEEP_LEVELS || (state & 3))
                break;
            h++;
        }
        w->height[s] = h;
        w->offset[s] = (uint32_t)links;
        links += h;
    }
    w->height[n] = SWEEP_LEVELS;
    w->offset[n] = 0;
    w->link_bytes = links * sizeof(uint32_t);
    w->next = geo_alloc(w->a, w->link_bytes);
    w->prev = geo_alloc(w->a, w->link_bytes);
    if (!w->next || !w->prev)
        return false;
    for (uint32_t lv = 0; lv < SWEEP_LEVELS; lv++)
        w->next[lv] = SWEEP_NIL;
    return true;
}

geo_status geo_ring_index_find_crossings(geo_ring_index *ix)
{
    sweep w = {.ix = ix, .a = ix->allocator, .n = ix->seg_count};
    uint32_t n = w.n;
    size_t event_bytes = (size_t)2 * n * sizeof(sweep_event);
    sweep_event *ev = geo_alloc(w.a, event_bytes);
    w.left_bytes = (size_t)(n ? n : 1) * sizeof(uint32_t);
    w.offset_bytes = ((size_t)n + 1) * sizeof(uint32_t);
    w.height_bytes = (size_t)n + 1;
    w.flag_bytes = (size_t)n + 1;
    w.gone_bytes = (size_t)ix->ring_count + 1;
    w.first_bytes = ((size_t)ix->ring_count + 1) * sizeof(uint32_t);
    w.left = geo_alloc(w.a, w.left_bytes);
    w.right = geo_alloc(w.a, w.left_bytes);
    w.offset = geo_alloc(w.a, w.offset_bytes);
    w.height = geo_alloc(w.a, w.height_bytes);
    w.active = geo_alloc_zeroed(w.a, w.flag_bytes);
    w.gone = geo_alloc_zeroed(w.a, w.gone_bytes);
    w.ring_first = geo_alloc(w.a, w.first_bytes);
    bool ok = ev && w.left && w.right && w.offset && w.height && w.active && w.gone && w.ring_first && sweep_nodes(&w);
    if (ok) {
        uint32_t r = 0;
        for (uint32_t s = 0; s < n; s++) {
            while (r <= ix->seg_ring[s])
                w.ring_first[r++] = s;
            uint32_t i = ix->seg_start[s], j = ix->seg_end[s];
            bool forward = lex_less(pt(&w, i), pt(&w, j));
            w.left[s] = forward ? i : j;
            w.right[s] = forward ? j : i;
            const double *l = pt(&w, w.left[s]), *h = pt(&w, w.right[s]);
            ev[2 * (size_t)s] = (sweep_event){l[0], l[1], s << 1};
            ev[2 * (size_t)s + 1] = (sweep_event){h[0], h[1], s << 1 | 1};
        }
        while (r <= ix->ring_count)
            w.ring_first[r++] = n;
        geo_sort(ev, (size_t)2 * n, sizeof *ev, event_order);
        for (size_t i = 0; i < (size_t)2 * n && ok;) {
            size_t j = i + 1;
            while (j < (size_t)2 * n && ev[j].x == ev[i].x && ev[j].y == ev[i].y)
                j++;
            ok = sweep_point(&w, ev + i, j - i);
            i = j;
        }
    }
    geo_free(w.a, ev, event_bytes);
    sweep_free(&w);
    return ok ? GEO_OK : geo_fail_oom();
}
