/* Welding and T-junction repair of a BSP CSG's fragments. See
 * internal/csg_repair.h.
 *
 * The steps, each its own function:
 *   weld            corners within the tolerance become one vertex
 *   clean           repeated corners and spikes (a b a) go, and polygons
 *                   with no area (every corner within half the tolerance of
 *                   one line)
 *   split_tjunctions every edge not matched by an opposite edge gets the
 *                   vertices of unmatched edges that lie on it
 *   cancel_opposite a polygon and its reversed copy cancel
 * clean and split_tjunctions alternate until no edge takes a vertex: a
 * vertex inserted into one side of an edge can leave a sliver whose removal
 * opens the edge on the other. Everything runs in doubles; positions are
 * rounded to the mesh's floats only at the end, after the topology is
 * fixed, so the rounding can move points but not open the surface. */
#include <math.h>
#include <string.h>

#include "geo/vecmath.h"
#include "internal/alloc.h"
#include "internal/csg_repair.h"
#include "internal/error.h"
#include "internal/growable.h"
#include "internal/sort.h"
#include "internal/union_find.h"

/* Rounds of clean + split: each round settles the edges opened by the
 * previous one; real inputs settle in two or three. */
#define REPAIR_MAX_ROUNDS 16

typedef struct u32vec {
    uint32_t *v;
    size_t n, cap;
} u32vec;

static bool vec_reserve(const geo_allocator *a, u32vec *l, size_t need)
{
    return geo_grow(a, (void **)&l->v, &l->cap, need, sizeof *l->v, 64);
}

static bool vec_push(const geo_allocator *a, u32vec *l, uint32_t x)
{
    if (!vec_reserve(a, l, l->n + 1))
        return false;
    l->v[l->n++] = x;
    return true;
}

static void vec_free(const geo_allocator *a, u32vec *l)
{
    geo_free(a, l->v, l->cap * sizeof *l->v);
    memset(l, 0, sizeof *l);
}

/* Polygons over welded vertices, compressed rows: polygon p is
 * idx[off[p] .. off[p + 1]). */
typedef struct soup {
    const geo_allocator *a;
    double tol;
    double *pos; /* xyz per vertex */
    uint32_t nv;
    u32vec idx, off;
    geo_csg_repair_stats st;
} soup;

static uint32_t poly_count(const soup *s)
{
    return (uint32_t)(s->off.n - 1);
}

/* ---- weld ------------------------------------------------------------------ */

typedef struct cell_entry {
    int64_t k[3];
    uint32_t id;
} cell_entry;

static int cmp_keys(const int64_t *a, const int64_t *b)
{
    for (int i = 0; i < 3; i++)
        if (a[i] != b[i])
            return a[i] < b[i] ? -1 : 1;
    return 0;
}

static int cmp_cell(const void *x, const void *y)
{
    const cell_entry *a = x, *b = y;
    int c = cmp_keys(a->k, b->k);
    return c ? c : (a->id < b->id ? -1 : a->id > b->id);
}

static size_t lower_bound_cell(const cell_entry *e, size_t n, const int64_t *k)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (cmp_keys(e[mid].k, k) < 0)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

static double dist2(const double *a, const double *b)
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return geo_d3_dot(d, d);
}

/* Corners within the tolerance of each other (transitively) become one
 * vertex, at the position of the first of them. Points within tol lie in
 * the same or adjacent cells of a grid of side 2 tol. */
static geo_status weld(soup *s, const double *corners, uint32_t n, uint32_t *vertex_of)
{
    const double h = 2 * s->tol;
    cell_entry *e = geo_alloc_array(s->a, n, sizeof *e);
    uint32_t *parent = geo_alloc_array(s->a, n, sizeof *parent);
    s->pos = geo_alloc_array(s->a, 3 * (uint64_t)n, sizeof *s->pos);
    geo_status st = GEO_OK;
    if (!e || !parent || !s->pos) {
        st = geo_fail_oom();
        goto done;
    }
    for (uint32_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++) {
            double q = floor(corners[3 * (size_t)i + k] / h);
            /* the epsilon check of the caller keeps coordinates / tol far below this */
            if (!(fabs(q) < 4e18)) {
                st = geo_fail(GEO_ERR_LIMIT, "csg: coordinate %g is too large for the weld tolerance %g",
                              corners[3 * (size_t)i + k], s->tol);
                goto done;
            }
            e[i].k[k] = (int64_t)q;
        }
        e[i].id = i;
        parent[i] = i;
    }
    geo_sort(e, n, sizeof *e, cmp_cell);
    const double tol2 = s->tol * s->tol;
    for (size_t x = 0; x < n; x++) {
        const uint32_t i = e[x].id;
        for (int d = 0; d < 27; d++) {
            int64_t k[3] = {e[x].k[0] + d % 3 - 1, e[x].k[1] + (d / 3) % 3 - 1, e[x].k[2] + d / 9 - 1};
            /* each pair is seen from both sides: look only at the cells after this one, and at
             * the later entries of this one */
            int c = cmp_keys(k, e[x].k);
            if (c < 0)
                continue;
            size_t y = c == 0 ? x + 1 : lower_bound_cell(e, n, k);
            for (; y < n && cmp_keys(e[y].k, k) == 0; y++)
                if (dist2(corners + 3 * (size_t)i, corners + 3 * (size_t)e[y].id) <= tol2)
                    geo_uf_union(parent, i, e[y].id);
        }
    }
    /* the root of a set is its smallest corner, so it is numbered first */
    s->nv = 0;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t r = geo_uf_find(parent, i);
        if (r == i) {
            memcpy(s->pos + 3 * (size_t)s->nv, corners + 3 * (size_t)i, 3 * sizeof *s->pos);
            vertex_of[i] = s->nv++;
        } else {
            vertex_of[i] = vertex_of[r];
        }
    }
done:
    geo_free_array(s->a, e, n, sizeof *e);
    geo_free_array(s->a, parent, n, sizeof *parent);
    return st;
}

/* ---- clean --------------------------------------------------------------- */

static void remove_at(uint32_t *v, uint32_t *n, uint32_t i)
{
    memmove(v + i, v + i + 1, (*n - i - 1) * sizeof *v);
    (*n)--;
}

/* Drops repeated corners (a a) and spikes (a b a: an edge walked there and
 * back) from a cyclic corner list; 0 when fewer than 3 corners are left. */
static uint32_t clean_cycle(uint32_t *v, uint32_t n)
{
    bool changed = true;
    while (changed && n >= 3) {
        changed = false;
        for (uint32_t i = 0; i < n; i++) {
            uint32_t j = (i + 1) % n, k = (i + 2) % n;
            if (v[i] == v[j]) {
                remove_at(v, &n, j);
                changed = true;
                break;
            }
            if (v[i] == v[k]) {
                /* drop b and the second a, the larger position first */
                uint32_t hi = j > k ? j : k, lo = j > k ? k : j;
                remove_at(v, &n, hi);
                remove_at(v, &n, lo);
                changed = true;
                break;
            }
        }
    }
    if (n == 2 && v[0] == v[1])
        n = 1;
    return n >= 3 ? n : 0;
}

/* A polygon with no area to speak of: every corner within half the
 * tolerance of the line of its longest edge. Half, so that the corners of
 * a polygon dropped here lie well within the tolerance split_tjunctions
 * inserts them with, whatever the rounding of the two tests. Distances are
 * taken from the edge's first corner, so far-off coordinates keep their
 * digits. */
static bool is_flat(const soup *s, const uint32_t *v, uint32_t n)
{
    uint32_t e = 0;
    double longest = -1;
    for (uint32_t i = 0; i < n; i++) {
        double l = dist2(s->pos + 3 * (size_t)v[i], s->pos + 3 * (size_t)v[(i + 1) % n]);
        if (l > longest) {
            longest = l;
            e = i;
        }
    }
    if (!(longest > 0))
        return true;
    const double *a = s->pos + 3 * (size_t)v[e], *b = s->pos + 3 * (size_t)v[(e + 1) % n];
    double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double limit2 = 0.25 * s->tol * s->tol;
    for (uint32_t i = 0; i < n; i++) {
        const double *p = s->pos + 3 * (size_t)v[i];
        double w[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]}, c[3];
        geo_d3_cross(w, d, c);
        if (geo_d3_dot(c, c) / longest > limit2)
            return false;
    }
    return true;
}

/* Cleans every polygon and drops the ones left with no area. */
static void clean(soup *s)
{
    uint32_t np = poly_count(s), w = 0, out = 0;
    for (uint32_t p = 0; p < np; p++) {
        uint32_t first = s->off.v[p], n = s->off.v[p + 1] - first;
        memmove(s->idx.v + w, s->idx.v + first, n * sizeof *s->idx.v);
        n = clean_cycle(s->idx.v + w, n);
        if (n == 0 || is_flat(s, s->idx.v + w, n)) {
            s->st.dropped++;
            continue;
        }
        s->off.v[out++] = w;
        w += n;
    }
    s->off.v[out] = w;
    s->off.n = out + 1;
    s->idx.n = w;
}

/* ---- T-junctions ------------------------------------------------------------ */

typedef struct half_edge {
    uint32_t lo, hi;
    int32_t dir; /* +1 lo -> hi, -1 hi -> lo */
} half_edge;

static int cmp_half(const void *x, const void *y)
{
    const half_edge *a = x, *b = y;
    if (a->lo != b->lo)
        return a->lo < b->lo ? -1 : 1;
    if (a->hi != b->hi)
        return a->hi < b->hi ? -1 : 1;
    return (a->dir > b->dir) - (a->dir < b->dir);
}

typedef struct vx {
    double x;
    uint32_t id;
} vx;

static int cmp_vx(const void *p, const void *q)
{
    const vx *a = p, *b = q;
    if (a->x != b->x)
        return a->x < b->x ? -1 : 1;
    return a->id < b->id ? -1 : a->id > b->id;
}

typedef struct hit {
    double t;
    uint32_t id;
} hit;

static int cmp_hit(const void *p, const void *q)
{
    const hit *a = p, *b = q;
    if (a->t != b->t)
        return a->t < b->t ? -1 : 1;
    return a->id < b->id ? -1 : a->id > b->id;
}

static bool pair_is_open(const half_edge *open, size_t n, uint32_t a, uint32_t b)
{
    half_edge key = {a < b ? a : b, a < b ? b : a, 0};
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        int c = open[mid].lo != key.lo ? (open[mid].lo < key.lo ? -1 : 1)
                                       : (open[mid].hi != key.hi ? (open[mid].hi < key.hi ? -1 : 1) : 0);
        if (c == 0)
            return true;
        if (c < 0)
            lo = mid + 1;
        else
            hi = mid;
    }
    return false;
}

/* One round: finds the edges whose two directions do not balance (open
 * edges) and inserts into each open edge, in order along it, the vertices
 * of open edges that lie on it within the tolerance. *inserted counts them. */
static geo_status split_tjunctions(soup *s, uint32_t *inserted)
{
    *inserted = 0;
    const size_t ne = s->idx.n;
    const uint32_t np = poly_count(s);
    half_edge *h = geo_alloc_array(s->a, ne ? ne : 1, sizeof *h);
    vx *verts = NULL;
    hit *hits = NULL;
    size_t hit_cap = 0, open_n = 0, nvx = 0;
    u32vec idx = {0}, off = {0};
    geo_status st = GEO_OK;
    if (!h)
        return geo_fail_oom();
    size_t k = 0;
    for (uint32_t p = 0; p < np; p++) {
        uint32_t first = s->off.v[p], n = s->off.v[p + 1] - first;
        for (uint32_t i = 0; i < n; i++) {
            uint32_t a = s->idx.v[first + i], b = s->idx.v[first + (i + 1) % n];
            h[k++] = a < b ? (half_edge){a, b, 1} : (half_edge){b, a, -1};
        }
    }
    geo_sort(h, ne, sizeof *h, cmp_half);
    /* the open pairs, compacted to the front of h (sorted) */
    for (size_t i = 0; i < ne;) {
        size_t j = i;
        int sum = 0;
        for (; j < ne && h[j].lo == h[i].lo && h[j].hi == h[i].hi; j++)
            sum += h[j].dir;
        if (sum != 0)
            h[open_n++] = (half_edge){h[i].lo, h[i].hi, sum};
        i = j;
    }
    if (open_n == 0)
        goto done;
    /* the open edges' vertices, sorted by x for a sweep along each edge */
    verts = geo_alloc_array(s->a, 2 * open_n, sizeof *verts);
    if (!verts) {
        st = geo_fail_oom();
        goto done;
    }
    for (size_t i = 0; i < open_n; i++) {
        verts[nvx++] = (vx){s->pos[3 * (size_t)h[i].lo], h[i].lo};
        verts[nvx++] = (vx){s->pos[3 * (size_t)h[i].hi], h[i].hi};
    }
    geo_sort(verts, nvx, sizeof *verts, cmp_vx);
    {
        size_t u = 0;
        for (size_t i = 0; i < nvx; i++)
            if (u == 0 || verts[u - 1].id != verts[i].id || verts[u - 1].x != verts[i].x)
                verts[u++] = verts[i];
        nvx = u;
    }
    const double tol2 = s->tol * s->tol;
    if (!vec_reserve(s->a, &idx, s->idx.n) || !vec_reserve(s->a, &off, s->off.n)) {
        st = geo_fail_oom();
        goto done;
    }
    for (uint32_t p = 0; p < np && !st; p++) {
        uint32_t first = s->off.v[p], n = s->off.v[p + 1] - first;
        if (!vec_push(s->a, &off, (uint32_t)idx.n)) {
            st = geo_fail_oom();
            break;
        }
        for (uint32_t i = 0; i < n && !st; i++) {
            uint32_t a = s->idx.v[first + i], b = s->idx.v[first + (i + 1) % n];
            if (!vec_push(s->a, &idx, a)) {
                st = geo_fail_oom();
                break;
            }
            if (!pair_is_open(h, open_n, a, b))
                continue;
            const double *pa = s->pos + 3 * (size_t)a, *pb = s->pos + 3 * (size_t)b;
            double d[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
            double len2 = geo_d3_dot(d, d);
            if (!(len2 > 0))
                continue;
            double xlo = (pa[0] < pb[0] ? pa[0] : pb[0]) - s->tol, xhi = (pa[0] < pb[0] ? pb[0] : pa[0]) + s->tol;
            size_t lo = 0, hi = nvx;
            while (lo < hi) {
                size_t mid = lo + (hi - lo) / 2;
                if (verts[mid].x < xlo)
                    lo = mid + 1;
                else
                    hi = mid;
            }
            size_t nh = 0;
            for (size_t j = lo; j < nvx && verts[j].x <= xhi; j++) {
                uint32_t v = verts[j].id;
                if (v == a || v == b)
                    continue;
                const double *pv = s->pos + 3 * (size_t)v;
                double w[3] = {pv[0] - pa[0], pv[1] - pa[1], pv[2] - pa[2]};
                double t = geo_d3_dot(w, d) / len2;
                if (!(t > 0 && t < 1))
                    continue;
                double c[3] = {pa[0] + t * d[0], pa[1] + t * d[1], pa[2] + t * d[2]};
                if (dist2(pv, c) > tol2)
                    continue;
                if (!geo_grow(s->a, (void **)&hits, &hit_cap, nh + 1, sizeof *hits, 16)) {
                    st = geo_fail_oom();
                    break;
                }
                hits[nh++] = (hit){t, v};
            }
            if (st)
                break;
            geo_sort(hits, nh, sizeof *hits, cmp_hit);
            for (size_t j = 0; j < nh; j++)
                if (!vec_push(s->a, &idx, hits[j].id)) {
                    st = geo_fail_oom();
                    break;
                }
            *inserted += (uint32_t)nh;
        }
    }
    if (!st && !vec_push(s->a, &off, (uint32_t)idx.n))
        st = geo_fail_oom();
    if (!st && *inserted) {
        vec_free(s->a, &s->idx);
        vec_free(s->a, &s->off);
        s->idx = idx;
        s->off = off;
        idx = (u32vec){0};
        off = (u32vec){0};
        s->st.tjunctions += *inserted;
    }
done:
    vec_free(s->a, &idx);
    vec_free(s->a, &off);
    geo_free(s->a, hits, hit_cap * sizeof *hits);
    geo_free_array(s->a, verts, 2 * open_n, sizeof *verts);
    geo_free_array(s->a, h, ne ? ne : 1, sizeof *h);
    return st;
}

/* ---- opposite copies --------------------------------------------------------- */

typedef struct poly_key {
    uint64_t hash;
    uint32_t n, id;
    int32_t sign; /* +1: its canonical cycle runs forward, -1: backward */
    uint32_t start;
} poly_key;

static int cmp_key(const void *x, const void *y)
{
    const poly_key *a = x, *b = y;
    if (a->hash != b->hash)
        return a->hash < b->hash ? -1 : 1;
    if (a->n != b->n)
        return a->n < b->n ? -1 : 1;
    return a->id < b->id ? -1 : a->id > b->id;
}

/* Corner i of polygon p's canonical cycle: from its smallest vertex, in
 * the direction whose second corner is smaller. */
static uint32_t canon_at(const soup *s, const poly_key *k, uint32_t i)
{
    const uint32_t *v = s->idx.v + s->off.v[k->id];
    uint32_t j = k->sign > 0 ? (k->start + i) % k->n : (k->start + k->n - i % k->n) % k->n;
    return v[j];
}

static poly_key make_key(const soup *s, uint32_t p)
{
    const uint32_t *v = s->idx.v + s->off.v[p];
    uint32_t n = s->off.v[p + 1] - s->off.v[p], m = 0;
    for (uint32_t i = 1; i < n; i++)
        if (v[i] < v[m])
            m = i;
    poly_key k = {0, n, p, 1, m};
    k.sign = v[(m + 1) % n] < v[(m + n - 1) % n] ? 1 : -1;
    uint64_t h = 0x243f6a8885a308d3ULL;
    for (uint32_t i = 0; i < n; i++)
        h = (h ^ canon_at(s, &k, i)) * 0x9e3779b97f4a7c15ULL;
    k.hash = h ^ (h >> 31);
    return k;
}

static bool same_cycle(const soup *s, const poly_key *a, const poly_key *b)
{
    if (a->n != b->n)
        return false;
    for (uint32_t i = 0; i < a->n; i++)
        if (canon_at(s, a, i) != canon_at(s, b, i))
            return false;
    return true;
}

/* A polygon and a reversed copy of it bound nothing (both solids'
 * faces kept on one plane): each such pair goes. */
static geo_status cancel_opposite(soup *s)
{
    const uint32_t np = poly_count(s);
    if (np == 0)
        return GEO_OK;
    poly_key *k = geo_alloc_array(s->a, np, sizeof *k);
    bool *drop = geo_alloc_zeroed(s->a, np * sizeof *drop);
    if (!k || !drop) {
        geo_free_array(s->a, k, np, sizeof *k);
        geo_free(s->a, drop, np * sizeof *drop);
        return geo_fail_oom();
    }
    for (uint32_t p = 0; p < np; p++)
        k[p] = make_key(s, p);
    geo_sort(k, np, sizeof *k, cmp_key);
    bool any = false;
    for (uint32_t i = 0; i < np; i++) {
        if (drop[k[i].id])
            continue;
        for (uint32_t j = i + 1; j < np && k[j].hash == k[i].hash && k[j].n == k[i].n; j++)
            if (!drop[k[j].id] && k[j].sign != k[i].sign && same_cycle(s, &k[i], &k[j])) {
                drop[k[i].id] = drop[k[j].id] = true;
                any = true;
                break;
            }
    }
    if (any) {
        uint32_t w = 0, out = 0;
        for (uint32_t p = 0; p < np; p++) {
            uint32_t first = s->off.v[p], n = s->off.v[p + 1] - first;
            if (drop[p]) {
                s->st.dropped++;
                continue;
            }
            memmove(s->idx.v + w, s->idx.v + first, n * sizeof *s->idx.v);
            s->off.v[out++] = w;
            w += n;
        }
        s->off.v[out] = w;
        s->off.n = out + 1;
        s->idx.n = w;
    }
    geo_free_array(s->a, k, np, sizeof *k);
    geo_free(s->a, drop, np * sizeof *drop);
    return GEO_OK;
}

/* ---- output ------------------------------------------------------------------ */

static geo_status to_mesh(const soup *s, geo_mesh **out)
{
    const uint32_t np = poly_count(s);
    uint32_t *remap = geo_alloc_array(s->a, s->nv ? s->nv : 1, sizeof *remap);
    if (!remap)
        return geo_fail_oom();
    for (uint32_t i = 0; i < s->nv; i++)
        remap[i] = UINT32_MAX;
    uint32_t used = 0;
    for (size_t i = 0; i < s->idx.n; i++)
        if (remap[s->idx.v[i]] == UINT32_MAX)
            remap[s->idx.v[i]] = used++;
    geo_mesh *m = NULL;
    geo_status st = geo_mesh_create(s->a, &m);
    if (!st)
        st = geo_mesh_reserve(m, used, np, (uint32_t)s->idx.n);
    uint32_t first = 0;
    if (!st && used)
        st = geo_mesh_add_vertices(m, used, &first);
    if (!st) {
        for (uint32_t i = 0; i < s->nv; i++)
            if (remap[i] != UINT32_MAX)
                for (int c = 0; c < 3; c++)
                    m->positions[3 * (size_t)(first + remap[i]) + c] = (float)s->pos[3 * (size_t)i + c];
        for (size_t i = 0; i < s->idx.n; i++)
            s->idx.v[i] = first + remap[s->idx.v[i]];
        for (uint32_t p = 0; p < np && !st; p++)
            st = geo_mesh_add_face(m, s->idx.v + s->off.v[p], s->off.v[p + 1] - s->off.v[p]);
    }
    geo_free_array(s->a, remap, s->nv ? s->nv : 1, sizeof *remap);
    if (st) {
        if (!m)
            return st;
        geo_mesh_destroy(m);
        return st;
    }
    *out = m;
    return GEO_OK;
}

geo_status geo_csg_repair(const geo_allocator *allocator, const double *corners, const uint32_t *offsets,
                          uint32_t polygon_count, double tolerance, geo_mesh **out, geo_csg_repair_stats *stats)
{
    *out = NULL;
    soup s;
    memset(&s, 0, sizeof s);
    s.a = allocator;
    s.tol = tolerance;
    const uint32_t n = offsets[polygon_count];
    s.st.corners = n;
    geo_status st = GEO_OK;
    if (!vec_reserve(allocator, &s.idx, n ? n : 1) || !vec_reserve(allocator, &s.off, (size_t)polygon_count + 1))
        st = geo_fail_oom();
    /* weld corners into vertices */
    if (!st)
        st = weld(&s, corners, n, s.idx.v);
    if (!st) {
        s.idx.n = n;
        memcpy(s.off.v, offsets, ((size_t)polygon_count + 1) * sizeof *offsets);
        s.off.n = (size_t)polygon_count + 1;
        s.st.vertices = s.nv;
    }
    /* alternate cleaning and T-junction splitting until no edge takes a vertex */
    for (int round = 0; round < REPAIR_MAX_ROUNDS && !st; round++) {
        clean(&s);
        uint32_t inserted;
        st = split_tjunctions(&s, &inserted);
        if (!inserted)
            break;
    }
    /* cancel pairs of opposite copies, then clean what they leave */
    if (!st)
        st = cancel_opposite(&s);
    if (!st) {
        clean(&s);
        st = to_mesh(&s, out);
    }
    vec_free(allocator, &s.idx);
    vec_free(allocator, &s.off);
    geo_free_array(allocator, s.pos, 3 * (uint64_t)n, sizeof *s.pos);
    if (stats)
        *stats = s.st;
    return st;
}
