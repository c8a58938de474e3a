/* Checking the rings of a polygon with holes before it is triangulated:
 * holes outside the outline or inside another hole, and the
 * point-in-domain test that trims a triangulation of a polygon whose rings
 * cross back to the outline minus its holes (the crossings themselves are
 * found by polygon_crossings.c). See internal/polygon.h.
 *
 * Every decision is taken by an exact orientation test (a floating-point
 * filter, then an exact expansion sum as in Shewchuk's predicates), so a
 * near-tangent hole is never called crossing by rounding, nor the reverse.
 * The rays of the point queries meet the segments through a uniform grid
 * over them. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/polygon.h"

/* ---- exact orientation --------------------------------------------------- */

static void two_sum(double a, double b, double *x, double *y)
{
    *x = a + b;
    double bv = *x - a, av = *x - bv;
    *y = (a - av) + (b - bv);
}

/* h (m + 1 terms) = e (m terms, nonoverlapping, increasing) + b */
static size_t grow_expansion(const double *e, size_t m, double b, double *h)
{
    double q = b;
    for (size_t i = 0; i < m; i++)
        two_sum(q, e[i], &q, &h[i]);
    h[m] = q;
    return m + 1;
}

/* The sign of (b - a) x (c - a) with no rounding: each difference is split
 * into its rounded value and its error, each product of parts into a sum of
 * two doubles (fma), and the 16 terms are summed as a nonoverlapping
 * expansion whose largest nonzero term has the sign of the total. */
static int orient_exact(const double *a, const double *b, const double *c)
{
    double d[4][2];
    const double u[4][2] = {{b[0], a[0]}, {c[1], a[1]}, {b[1], a[1]}, {c[0], a[0]}};
    for (int k = 0; k < 4; k++) {
        double x = u[k][0] - u[k][1];
        double bv = u[k][0] - x, av = x + bv;
        d[k][0] = x;
        d[k][1] = (u[k][0] - av) + (bv - u[k][1]);
    }
    double terms[16];
    int n = 0;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            double p = d[0][i] * d[1][j];
            terms[n++] = p;
            terms[n++] = fma(d[0][i], d[1][j], -p);
            double q = d[2][i] * d[3][j];
            terms[n++] = -q;
            terms[n++] = -fma(d[2][i], d[3][j], -q);
        }
    double e[17], h[17];
    size_t m = 0;
    for (int k = 0; k < 16; k++) {
        m = grow_expansion(e, m, terms[k], h);
        memcpy(e, h, m * sizeof *e);
    }
    for (size_t k = m; k-- > 0;)
        if (e[k] != 0)
            return e[k] > 0 ? 1 : -1;
    return 0;
}

/* Shewchuk's orient2d filter bound (3 + 16 eps) eps, eps = 2^-53. */
#define ORIENT_BOUND ((3.0 + 16.0 * 0x1p-53) * 0x1p-53)

int geo_orient2d_sign(const double *a, const double *b, const double *c)
{
    double l = (b[0] - a[0]) * (c[1] - a[1]), r = (b[1] - a[1]) * (c[0] - a[0]);
    double det = l - r, bound = ORIENT_BOUND * (fabs(l) + fabs(r));
    if (det > bound)
        return 1;
    if (-det > bound)
        return -1;
    return orient_exact(a, b, c);
}

/* ---- the segment grid ---------------------------------------------------- */

static uint32_t cell_x(const geo_ring_index *ix, double x)
{
    double f = (x - ix->x0) * ix->inv_w;
    if (!(f > 0))
        return 0;
    return f >= ix->nx ? ix->nx - 1 : (uint32_t)f;
}

static uint32_t cell_y(const geo_ring_index *ix, double y)
{
    double f = (y - ix->y0) * ix->inv_h;
    if (!(f > 0))
        return 0;
    return f >= ix->ny ? ix->ny - 1 : (uint32_t)f;
}

/* Calls visit(ctx, cell) for every cell segment s passes through: column
 * by column, the rows its y spans there (one more row on each side, so
 * that rounding in the interpolation never leaves out a cell it touches;
 * within its bounding box). Registering a long diagonal segment in its
 * whole bounding box would put it in (length / cell)^2 cells instead. */
static void seg_cells(const geo_ring_index *ix, uint32_t s, void (*visit)(void *, size_t), void *ctx)
{
    const double *a = geo_ring_seg_a(ix, s), *b = geo_ring_seg_b(ix, s);
    if (a[0] > b[0]) {
        const double *t = a;
        a = b, b = t;
    }
    uint32_t x0 = cell_x(ix, a[0]), x1 = cell_x(ix, b[0]);
    uint32_t ylo = cell_y(ix, fmin(a[1], b[1])), yhi = cell_y(ix, fmax(a[1], b[1]));
    double dx = b[0] - a[0], slope = dx > 0 ? (b[1] - a[1]) / dx : 0;
    for (uint32_t x = x0; x <= x1; x++) {
        uint32_t r0 = ylo, r1 = yhi;
        if (dx > 0 && x0 != x1) {
            double left = fmax(a[0], ix->x0 + x / ix->inv_w), right = fmin(b[0], ix->x0 + (x + 1) / ix->inv_w);
            if (x == x0)
                left = a[0];
            if (x == x1)
                right = b[0];
            double ya = a[1] + (left - a[0]) * slope, yb = a[1] + (right - a[0]) * slope;
            uint32_t c0 = cell_y(ix, fmin(ya, yb)), c1 = cell_y(ix, fmax(ya, yb));
            r0 = c0 > ylo ? c0 - 1 : ylo;
            r1 = c1 < yhi ? c1 + 1 : yhi;
            if (r0 < ylo)
                r0 = ylo;
            if (r1 > yhi)
                r1 = yhi;
        }
        for (uint32_t y = r0; y <= r1; y++)
            visit(ctx, (size_t)y * ix->nx + x);
    }
}

typedef struct fill_ctx {
    geo_ring_index *ix;
    uint32_t s;
    bool count_only;
    uint64_t entries;
} fill_ctx;

static void fill_visit(void *p, size_t cell)
{
    fill_ctx *f = p;
    f->entries++;
    if (f->count_only)
        f->ix->cell_start[cell + 1]++;
    else
        f->ix->cell_seg[f->ix->cell_fill[cell]++] = f->s;
}

/* Registers every segment in the cells it passes through; with
 * `count_only` it only counts them (the first pass sizes the arrays).
 * Returns the number of entries, or UINT64_MAX past `limit`. */
static uint64_t fill_cells(geo_ring_index *ix, bool count_only, uint64_t limit)
{
    fill_ctx f = {ix, 0, count_only, 0};
    for (uint32_t s = 0; s < ix->seg_count; s++) {
        f.s = s;
        seg_cells(ix, s, fill_visit, &f);
        if (f.entries > limit)
            return UINT64_MAX;
    }
    return f.entries;
}

void geo_ring_index_free(geo_ring_index *ix)
{
    const geo_allocator *a = ix->allocator;
    geo_free(a, ix->seg_start, ix->seg_bytes);
    geo_free(a, ix->seg_end, ix->seg_bytes);
    geo_free(a, ix->seg_ring, ix->seg_bytes);
    geo_free(a, ix->stamp, ix->seg_bytes);
    geo_free(a, ix->touched, ix->seg_bytes);
    geo_free(a, ix->cell_start, ix->cell_bytes);
    geo_free(a, ix->cell_fill, ix->cell_bytes);
    geo_free(a, ix->cell_seg, ix->entry_bytes);
    geo_free(a, ix->rings, ix->ring_bytes);
    geo_free(a, ix->parity, ix->parity_bytes);
    memset(ix, 0, sizeof *ix);
}

geo_status geo_ring_index_build(const geo_polygon2d *poly, const geo_allocator *a, geo_ring_index *ix)
{
    memset(ix, 0, sizeof *ix);
    ix->allocator = a;
    ix->xy = poly->xy;
    ix->ring_offsets = poly->ring_offsets;
    ix->ring_count = poly->ring_count;
    uint32_t total = poly->ring_count ? poly->ring_offsets[poly->ring_count] : 0;
    ix->seg_bytes = ((size_t)total + 1) * sizeof(uint32_t);
    ix->ring_bytes = ((size_t)poly->ring_count + 1) * sizeof *ix->rings;
    ix->parity_bytes = (size_t)poly->ring_count + 1;
    ix->seg_start = geo_alloc(a, ix->seg_bytes);
    ix->seg_end = geo_alloc(a, ix->seg_bytes);
    ix->seg_ring = geo_alloc(a, ix->seg_bytes);
    ix->stamp = geo_alloc_zeroed(a, ix->seg_bytes);
    ix->touched = geo_alloc(a, ix->seg_bytes);
    ix->rings = geo_alloc_zeroed(a, ix->ring_bytes);
    ix->parity = geo_alloc_zeroed(a, ix->parity_bytes);
    if (!ix->seg_start || !ix->seg_end || !ix->seg_ring || !ix->stamp || !ix->touched || !ix->rings || !ix->parity)
        goto oom;
    /* segments between consecutive distinct points, the closing one too */
    double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (uint32_t r = 0; r < poly->ring_count; r++) {
        uint32_t s = poly->ring_offsets[r], e = poly->ring_offsets[r + 1];
        for (uint32_t i = s; i < e; i++) {
            uint32_t j = i + 1 < e ? i + 1 : s;
            const double *p = poly->xy + 2 * (size_t)i, *q = poly->xy + 2 * (size_t)j;
            x0 = fmin(x0, p[0]), x1 = fmax(x1, p[0]);
            y0 = fmin(y0, p[1]), y1 = fmax(y1, p[1]);
            if (p[0] == q[0] && p[1] == q[1])
                continue;
            ix->seg_start[ix->seg_count] = i;
            ix->seg_end[ix->seg_count] = j;
            ix->seg_ring[ix->seg_count++] = r;
        }
    }
    /* about one segment per cell, in the proportions of the bounding box;
     * a polygon of long segments that would fill too many cells gets a
     * coarser grid */
    double w = x1 - x0, h = y1 - y0;
    if (!(w > 0))
        w = 1;
    if (!(h > 0))
        h = 1;
    double n = ix->seg_count > 0 ? ix->seg_count : 1;
    for (double scale = 1;; scale *= 0.25) {
        double nx = ceil(sqrt(n * scale * w / h)), ny = ceil(sqrt(n * scale * h / w));
        ix->nx = (uint32_t)fmin(fmax(nx, 1), 4096);
        ix->ny = (uint32_t)fmin(fmax(ny, 1), 4096);
        ix->x0 = x0, ix->y0 = y0;
        ix->inv_w = ix->nx / w;
        ix->inv_h = ix->ny / h;
        size_t cells = (size_t)ix->nx * ix->ny;
        geo_free(a, ix->cell_start, ix->cell_bytes);
        ix->cell_bytes = (cells + 1) * sizeof(uint32_t);
        ix->cell_start = geo_alloc_zeroed(a, ix->cell_bytes);
        if (!ix->cell_start)
            goto oom;
        uint64_t limit = 64 * (uint64_t)n + 1024;
        if ((ix->nx == 1 && ix->ny == 1) || limit > UINT32_MAX)
            limit = UINT32_MAX;
        uint64_t entries = fill_cells(ix, true, limit);
        if (entries == UINT64_MAX)
            continue;
        for (size_t c = 0; c < cells; c++)
            ix->cell_start[c + 1] += ix->cell_start[c];
        ix->entry_bytes = (size_t)entries * sizeof(uint32_t);
        ix->cell_seg = geo_alloc(a, ix->entry_bytes);
        ix->cell_fill = geo_alloc(a, ix->cell_bytes);
        if (!ix->cell_seg || !ix->cell_fill)
            goto oom;
        memcpy(ix->cell_fill, ix->cell_start, ix->cell_bytes);
        fill_cells(ix, false, UINT64_MAX);
        break;
    }
    return GEO_OK;
oom:
    geo_ring_index_free(ix);
    return geo_fail_oom();
}

/* ---- containment --------------------------------------------------------- */

/* Toggles ix->parity[r] for every ring r whose boundary the ray from pt
 * towards +x crosses an odd number of times (the half-open rule on y makes
 * a corner on the ray count once), for the rings touched listed in
 * ix->touched (a segment is met once per query, so seg_count entries
 * suffice); returns false when pt lies on a segment of a ring other
 * than `own` (then no parity is meaningful). Rings are counted whatever
 * their winding (even-odd). */
static bool ray_parity(geo_ring_index *ix, const double *pt, uint32_t own)
{
    ix->query++;
    if (ix->query == 0) {
        memset(ix->stamp, 0, ix->seg_bytes);
        ix->query = 1;
    }
    uint32_t row = cell_y(ix, pt[1]);
    bool clear = true;
    for (uint32_t x = cell_x(ix, pt[0]); x < ix->nx; x++) {
        size_t c = (size_t)row * ix->nx + x;
        for (uint32_t k = ix->cell_start[c]; k < ix->cell_start[c + 1]; k++) {
            uint32_t s = ix->cell_seg[k];
            if (ix->stamp[s] == ix->query)
                continue;
            ix->stamp[s] = ix->query;
            const double *a = geo_ring_seg_a(ix, s), *b = geo_ring_seg_b(ix, s);
            int o = geo_orient2d_sign(a, b, pt);
            if (o == 0 && ix->seg_ring[s] != own && fmin(a[0], b[0]) <= pt[0] && pt[0] <= fmax(a[0], b[0]) &&
                fmin(a[1], b[1]) <= pt[1] && pt[1] <= fmax(a[1], b[1]))
                clear = false;
            if ((a[1] > pt[1]) == (b[1] > pt[1]))
                continue;
            /* right of pt: pt left of the upward segment, right of a downward one */
            if ((b[1] > a[1] && o > 0) || (b[1] < a[1] && o < 0)) {
                ix->parity[ix->seg_ring[s]] ^= 1;
                ix->touched[ix->touched_count++] = ix->seg_ring[s];
            }
        }
    }
    return clear;
}

/* Resets the rings ray_parity touched: a query costs what its ray meets,
 * not the number of rings. */
static void clear_parity(geo_ring_index *ix)
{
    for (size_t k = 0; k < ix->touched_count; k++)
        ix->parity[ix->touched[k]] = 0;
    ix->touched_count = 0;
}

/* Where each ring that crosses nothing lies: a hole outside the outline or
 * inside another hole, or a hole around the whole outline. One corner
 * (the first of up to 8 that lies on no other ring) stands for the ring. */
static void find_containment(geo_ring_index *ix)
{
    for (uint32_t r = 0; r < ix->ring_count; r++) {
        geo_ring_report *rep = &ix->rings[r];
        if (rep->crosses_itself || rep->crosses_ring || rep->crossed || rep->contains_outline)
            continue;
        uint32_t s = ix->ring_offsets[r], e = ix->ring_offsets[r + 1];
        if (e - s < 3)
            continue;
        bool found = false;
        for (uint32_t i = s; i < e && i < s + 8 && !found; i++) {
            clear_parity(ix);
            if (!ray_parity(ix, ix->xy + 2 * (size_t)i, r))
                continue;
            found = true;
            if (r == 0) {
                for (uint32_t h = 1; h < ix->ring_count; h++)
                    if (ix->parity[h] && !ix->rings[h].crosses_itself) {
                        ix->rings[h].contains_outline = true;
                        break;
                    }
                continue;
            }
            if (!ix->parity[0]) {
                rep->outside = true;
                continue;
            }
            for (uint32_t h = 1; h < ix->ring_count; h++)
                if (h != r && ix->parity[h] && !ix->rings[h].crosses_itself) {
                    rep->inside_hole = true;
                    rep->hole_ring = h;
                    break;
                }
        }
    }
    clear_parity(ix);
}

geo_status geo_ring_index_check(geo_ring_index *ix, uint32_t *problem_count)
{
    geo_status status = geo_ring_index_find_crossings(ix);
    if (status)
        return status;
    find_containment(ix);
    uint32_t problems = 0;
    for (uint32_t r = 0; r < ix->ring_count; r++) {
        const geo_ring_report *rep = &ix->rings[r];
        problems += rep->crosses_itself + rep->crosses_ring + rep->outside + rep->inside_hole + rep->contains_outline;
        ix->any_crossing |= rep->crosses_itself || rep->crosses_ring;
    }
    ix->problem_count = problems;
    *problem_count = problems;
    return GEO_OK;
}

static void ring_name(char *buf, size_t size, uint32_t r)
{
    if (r == 0)
        snprintf(buf, size, "ring 0 (the outline)");
    else
        snprintf(buf, size, "ring %u (hole %u)", r, r - 1);
}

uint32_t geo_ring_index_messages(const geo_ring_index *ix, char (*messages)[GEO_TRIANGULATE_WARNING_SIZE],
                                 uint32_t max)
{
    uint32_t n = 0;
    char a[48], b[48];
#define SAY(...)                                                                                                   \
    do {                                                                                                           \
        if (n < max)                                                                                               \
            snprintf(messages[n], GEO_TRIANGULATE_WARNING_SIZE, __VA_ARGS__);                                      \
        n++;                                                                                                       \
    } while (0)
    for (uint32_t r = 0; r < ix->ring_count; r++) {
        const geo_ring_report *rep = &ix->rings[r];
        ring_name(a, sizeof a, r);
        if (rep->crosses_itself)
            SAY("%s crosses itself at edge %u (edge %u)", a, rep->self_edge, rep->self_other_edge);
        if (rep->crosses_ring) {
            ring_name(b, sizeof b, rep->cross_ring);
            SAY("%s crosses %s at edge %u (edge %u of ring %u)", a, b, rep->cross_edge, rep->cross_other_edge,
                rep->cross_ring);
        }
        if (rep->outside)
            SAY("%s lies outside the outline", a);
        if (rep->inside_hole) {
            ring_name(b, sizeof b, rep->hole_ring);
            SAY("%s lies inside %s", a, b);
        }
        if (rep->contains_outline)
            SAY("%s contains the outline", a);
    }
#undef SAY
    return n;
}

bool geo_ring_index_in_domain(geo_ring_index *ix, const double pt[2])
{
    clear_parity(ix);
    ray_parity(ix, pt, UINT32_MAX);
    bool inside = ix->parity[0];
    for (uint32_t h = 1; h < ix->ring_count && inside; h++)
        if (ix->parity[h])
            inside = false;
    return inside;
}

/* Whether a triangle lies wholly in the domain: its centroid does, no ring
 * segment crosses one of its edges, and no ring corner is inside it (a
 * small ring could sit inside without crossing anything). 1 inside, 0
 * outside (centroid out), -1 straddling a ring. */
int geo_ring_index_triangle_place(geo_ring_index *ix, const double *a, const double *b, const double *c)
{
    double centroid[2] = {(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3};
    if (!geo_ring_index_in_domain(ix, centroid))
        return 0;
    int turn = geo_orient2d_sign(a, b, c);
    if (turn == 0)
        return 1; /* no area to straddle anything */
    ix->query++;
    if (ix->query == 0) {
        memset(ix->stamp, 0, ix->seg_bytes);
        ix->query = 1;
    }
    uint32_t x0 = cell_x(ix, fmin(a[0], fmin(b[0], c[0]))), x1 = cell_x(ix, fmax(a[0], fmax(b[0], c[0])));
    uint32_t y0 = cell_y(ix, fmin(a[1], fmin(b[1], c[1]))), y1 = cell_y(ix, fmax(a[1], fmax(b[1], c[1])));
    const double *corner[3] = {a, b, c};
    for (uint32_t y = y0; y <= y1; y++)
        for (uint32_t x = x0; x <= x1; x++) {
            size_t cell = (size_t)y * ix->nx + x;
            for (uint32_t k = ix->cell_start[cell]; k < ix->cell_start[cell + 1]; k++) {
                uint32_t s = ix->cell_seg[k];
                if (ix->stamp[s] == ix->query)
                    continue;
                ix->stamp[s] = ix->query;
                const double *p = geo_ring_seg_a(ix, s), *q = geo_ring_seg_b(ix, s);
                /* p strictly inside */
                int o0 = geo_orient2d_sign(a, b, p) * turn, o1 = geo_orient2d_sign(b, c, p) * turn,
                    o2 = geo_orient2d_sign(c, a, p) * turn;
                if (o0 > 0 && o1 > 0 && o2 > 0)
                    return -1;
                for (int e = 0; e < 3; e++) {
                    const double *u = corner[e], *v = corner[(e + 1) % 3];
                    if (geo_orient2d_sign(u, v, p) * geo_orient2d_sign(u, v, q) < 0 &&
                        geo_orient2d_sign(p, q, u) * geo_orient2d_sign(p, q, v) < 0)
                        return -1;
                }
            }
        }
    return 1;
}
