/* The nearest-surface search: whether a face faces the way of the original
 * surface nearest its centroid, the way a mesh comparison judges it. A
 * uniform grid of the source's fan triangles answers the queries (or, for a
 * query or two on a triangle mesh, one sweep over every triangle). */
#include <float.h>
#include <string.h>

#include "internal/closest_point.h"
#include "lod/lod_state.h"

/* Nearest source triangles, for comparing a face with the surface it
 * replaces the way a mesh comparison does (the normal of the source triangle
 * nearest the face's centroid). A uniform grid of the source's fan triangles,
 * binned by centroid: it is built in a few linear passes (a BVH costs ten
 * times as much) and the queries come from few suspicious faces, each
 * starting with a good bound (the source position of one of its vertices). */
typedef struct source_grid {
    float lo[3], inv_h, h, reach; /* reach: largest centroid-to-corner distance */
    uint32_t dim[3], tri_count;
    uint32_t *cell_start; /* dim0 dim1 dim2 + 1 */
    uint32_t *cell_tri;   /* triangles by cell */
    const uint32_t *corner; /* 3 per triangle: source vertex ids */
    float *sphere;        /* 4 per triangle: a ball around it (centre, radius) */
    float *row_reach;     /* per row of cells (along x): the largest radius of its triangles' balls */
} source_grid;

static uint32_t grid_coord(const source_grid *g, float x, int k)
{
    float f = (x - g->lo[k]) * g->inv_h;
    if (!(f > 0))
        return 0;
    /* Converted as signed (one instruction; the value is in range). */
    return f >= (float)(g->dim[k] - 1) ? g->dim[k] - 1 : (uint32_t)(int32_t)f;
}

/* The grid of the source fan triangles. (Their normals are formed again
 * where a query needs one: few are asked for, and the memory is not touched.)
 * The grid only speeds the queries up, whose answers do not depend on how
 * the triangles are binned: the cell size comes from geo_lod_init's area. */
bool geo_lod_grid_build(lod *s)
{
    const geo_mesh *m = s->src;
    uint64_t fans = geo_mesh_triangle_count(m);
    if (fans > UINT32_MAX / 4)
        return false;
    uint32_t n = (uint32_t)fans;
    const float *lo = s->box_lo, *hi = s->box_hi;
    /* A triangle mesh's index array already lists the corners. */
    const uint32_t *corner = m->indices;
    if (fans != m->face_count) {
        size_t fan_bytes = ((size_t)n + 1) * 3 * sizeof(uint32_t);
        uint32_t *fan = geo_alloc(s->allocator, fan_bytes);
        if (!fan)
            return false;
        s->grid_corner_bytes = fan_bytes;
        size_t t = 0;
        for (uint32_t f = 0; f < m->face_count; f++) {
            const uint32_t *c = geo_mesh_face(m, f);
            for (uint32_t i = 1; i + 1 < geo_mesh_face_size(m, f); i++, t++)
                fan[t * 3] = c[0], fan[t * 3 + 1] = c[i], fan[t * 3 + 2] = c[i + 1];
        }
        corner = s->grid_corner = fan;
    }
    size_t cell_of_bytes = ((size_t)n + 1) * sizeof(uint32_t);
    uint32_t *cell_of = geo_alloc(s->allocator, cell_of_bytes);
    if (!cell_of)
        return false;
    /* Cells about twice a typical triangle, at most about two per triangle. */
    double ext[3], volume = 1;
    for (int k = 0; k < 3; k++) {
        ext[k] = fmax((double)hi[k] - lo[k], LOD_GRID_MIN_EXTENT);
        volume *= ext[k];
    }
    double h = LOD_GRID_CELL_SIDES * sqrt(s->area / (n ? n : 1));
    h = fmax(h, cbrt(volume / (LOD_GRID_CELLS_PER_TRIANGLE * (n ? n : 1))));
    h = fmax(h, fmax(ext[0], fmax(ext[1], ext[2])) / LOD_GRID_MAX_DIM);
    uint32_t dim[3] = {1, 1, 1};
    size_t cells = 1;
    /* A few huge triangles among small ones (one vertex far out) leave the
     * area per triangle no guide, and the extent alone sizes the cells: a
     * grid of mostly empty rows that every query walks. Coarser cells keep
     * it within a multiple of the triangle count (the answers do not
     * depend on the binning). */
    double max_cells = LOD_GRID_MAX_CELLS_PER_TRIANGLE * (n ? n : 1) + LOD_GRID_MIN_CELLS;
    for (;;) {
        cells = 1;
        for (int k = 0; k < 3 && h > 0 && isfinite(h); k++) {
            dim[k] = (uint32_t)fmin(ext[k] / h + 1, LOD_GRID_MAX_DIM);
            cells *= dim[k];
        }
        if (cells <= max_cells || !(h > 0 && isfinite(h)))
            break;
        h *= 2;
    }
    size_t bytes = sizeof(source_grid) + (cells + 1 + (size_t)n) * sizeof(uint32_t) +
                   ((size_t)n * 4 + cells / dim[0]) * sizeof(float);
    source_grid *g = h > 0 && isfinite(h) ? geo_alloc(s->allocator, bytes) : NULL;
    if (!g) {
        geo_free(s->allocator, cell_of, cell_of_bytes);
        return false;
    }
    g->cell_start = (uint32_t *)(g + 1);
    g->cell_tri = g->cell_start + cells + 1;
    g->corner = corner;
    g->sphere = (float *)(g->cell_tri + n);
    g->row_reach = g->sphere + (size_t)n * 4;
    memset(g->row_reach, 0, cells / dim[0] * sizeof *g->row_reach);
    for (int k = 0; k < 3; k++)
        g->lo[k] = lo[k], g->dim[k] = dim[k];
    g->h = (float)h;
    g->inv_h = (float)(1 / h);
    g->tri_count = n;
    memset(g->cell_start, 0, (cells + 1) * sizeof *g->cell_start);
    float reach = 0;
    for (uint32_t i = 0; i < n; i++) {
        const uint32_t *v = g->corner + (size_t)i * 3;
        const float *p0 = m->positions + (size_t)v[0] * 3, *p1 = m->positions + (size_t)v[1] * 3,
                    *p2 = m->positions + (size_t)v[2] * 3;
        float ctr[3];
        for (int k = 0; k < 3; k++)
            ctr[k] = (p0[k] + p1[k] + p2[k]) * (1.0f / 3);
        const float *pj[3] = {p0, p1, p2};
        float own2 = 0;
        for (int j = 0; j < 3; j++) {
            float d[3] = {pj[j][0] - ctr[0], pj[j][1] - ctr[1], pj[j][2] - ctr[2]};
            float r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            own2 = r2 > own2 ? r2 : own2;
        }
        float radius = sqrtf(own2);
        if (!(own2 <= FLT_MAX) || !isfinite(ctr[0] + ctr[1] + ctr[2])) {
            /* Past about 1e19 the squares overflow float (past FLT_MAX / 3
             * the centroid's sum does): an infinite ball would send every
             * query over the whole grid. Such triangles are measured in
             * double. */
            double cd[3], o2 = 0;
            for (int k = 0; k < 3; k++) {
                cd[k] = ((double)p0[k] + p1[k] + p2[k]) / 3;
                ctr[k] = (float)cd[k];
            }
            for (int j = 0; j < 3; j++) {
                double d[3] = {pj[j][0] - (double)ctr[0], pj[j][1] - (double)ctr[1], pj[j][2] - (double)ctr[2]};
                o2 = fmax(o2, d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            }
            radius = (float)sqrt(o2);
        }
        reach = radius > reach ? radius : reach;
        /* The triangle's ball: the radius rounded up well past the few
         * ulps the float distances may be off, so it surely holds it. */
        float *b = g->sphere + (size_t)i * 4;
        b[0] = ctr[0], b[1] = ctr[1], b[2] = ctr[2], b[3] = radius * (1 + LOD_RADIUS_ROUNDING_F);
        uint32_t cell = (grid_coord(g, ctr[2], 2) * dim[1] + grid_coord(g, ctr[1], 1)) * dim[0] +
                        grid_coord(g, ctr[0], 0);
        cell_of[i] = cell;
        g->cell_start[cell + 1]++;
        float *row_reach = g->row_reach + cell / dim[0];
        *row_reach = b[3] > *row_reach ? b[3] : *row_reach;
    }
    g->reach = reach * (1 + LOD_RADIUS_ROUNDING_F);
    for (size_t c = 0; c < cells; c++)
        g->cell_start[c + 1] += g->cell_start[c];
    for (uint32_t i = 0; i < n; i++)
        g->cell_tri[g->cell_start[cell_of[i]]++] = i;
    for (size_t c = cells; c > 0; c--)
        g->cell_start[c] = g->cell_start[c - 1];
    g->cell_start[0] = 0;
    geo_free(s->allocator, cell_of, cell_of_bytes);
    s->grid = g;
    s->grid_bytes = bytes;
    return true;
}

/* Squared distance from coordinate x to the slab of cells i along axis k,
 * widened by a thousandth of a cell and open at the grid's ends. */
static inline double slab_distance2(const source_grid *g, double x, uint32_t i, int k)
{
    double lo = g->lo[k] + ((double)i - LOD_GRID_SLAB_MARGIN) * g->h,
           hi = g->lo[k] + ((double)i + 1 + LOD_GRID_SLAB_MARGIN) * g->h;
    double d = i > 0 && x < lo ? lo - x : (i + 1 < g->dim[k] && x > hi ? x - hi : 0);
    return d * d;
}

/* One query of geo_lod_agrees_with_source_near: the centroid, the face's normal,
 * the sweep's running bounds, and the triangles met within a hair of the
 * nearest distance so far (the hair: `limit`, a little over `best`). */
typedef struct near_query {
    const float *pos;
    double p[3], nn;
    float n[3]; /* float, as the products of the normals' dot are formed */
    double best;  /* nearest squared distance so far */
    double limit; /* squared distances up to this tie with best (LOD_TIE_RELATIVE, plus hair) */
    double bound; /* distance beyond which nothing can be within limit (plus slack) */
    double slack; /* LOD_BOUND_SLACK of the diagonal: the bound's margin over float rounding */
    double hair;  /* LOD_TIE_ABSOLUTE of the diagonal squared: ties at distance zero */
    int sweep;    /* 0: find the nearest and keep the ties; 1: ask every tie (after an overflow) */
    uint32_t kept;
    bool overflow;
    const uint32_t *near[NEAR_KEEP];
    double near_d2[NEAR_KEEP];
} near_query;

static inline void near_set_best(near_query *q, double d2)
{
    q->best = d2;
    q->limit = d2 * (1 + LOD_TIE_RELATIVE) + q->hair;
    q->bound = sqrt(q->limit) + q->slack;
}

/* Whether source triangle v faces the query's way. */
static inline bool near_agrees(const near_query *q, const uint32_t v[3])
{
    const float *q0 = q->pos + (size_t)v[0] * 3, *q1 = q->pos + (size_t)v[1] * 3, *q2 = q->pos + (size_t)v[2] * 3;
    float e1[3] = {q1[0] - q0[0], q1[1] - q0[1], q1[2] - q0[2]};
    float e2[3] = {q2[0] - q0[0], q2[1] - q0[1], q2[2] - q0[2]};
    const float nf[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    double dot = q->n[0] * nf[0] + q->n[1] * nf[1] + q->n[2] * nf[2];
    double ff = (double)nf[0] * nf[0] + (double)nf[1] * nf[1] + (double)nf[2] * nf[2];
    return !(ff > 0) || dot > LOD_AGREE_COS * sqrt(q->nn * ff);
}

/* One source triangle of a sweep. The first lowers the nearest distance
 * and keeps the triangles within the hair of it so far; every triangle
 * within the final hair is among them, since the hair only shrinks. The
 * second sweep, needed only when more were met than fit, asks every
 * triangle within the hair. False: one of those disagrees. */
static inline bool near_visit(near_query *q, const uint32_t v[3])
{
    const float *q0 = q->pos + (size_t)v[0] * 3, *q1 = q->pos + (size_t)v[1] * 3, *q2 = q->pos + (size_t)v[2] * 3;
    double closest[3];
    double d2 = geo_closest_point_triangle(q->p, q0, q1, q2, closest);
    if (q->sweep == 0) {
        if (d2 < q->best)
            near_set_best(q, d2);
        if (d2 <= q->limit) {
            if (q->kept < NEAR_KEEP) {
                q->near[q->kept] = v;
                q->near_d2[q->kept++] = d2;
            } else {
                q->overflow = true;
            }
        }
        return true;
    }
    return d2 > q->limit || near_agrees(q, v);
}

/* A sweep over the grid's cells within reach. A triangle whose ball lies
 * farther than the bound (with a margin far above the rounding of either
 * distance) can neither be nearer nor within the hair, so it is passed over
 * without its exact distance. */
static bool near_sweep_grid(const source_grid *g, near_query *q)
{
    const double *p = q->p;
    double r = sqrt(q->limit) + g->reach;
    uint32_t c0[3], c1[3];
    for (int k = 0; k < 3; k++) {
        c0[k] = grid_coord(g, (float)(p[k] - r), k);
        c1[k] = grid_coord(g, (float)(p[k] + r), k);
    }
    for (uint32_t z = c0[2]; z <= c1[2]; z++)
        for (uint32_t y = c0[1]; y <= c1[1]; y++) {
            uint32_t row_id = z * g->dim[1] + y, row = row_id * g->dim[0];
            /* A row whose box (a little wider, for the rounding of the
             * binning; open outwards at the grid's sides, which take what
             * lies beyond) is farther than its largest ball plus the bound
             * holds nothing nearer. */
            double rr = g->row_reach[row_id] + q->bound;
            if (slab_distance2(g, p[1], y, 1) + slab_distance2(g, p[2], z, 2) > rr * rr)
                continue;
            for (uint32_t i = g->cell_start[row + c0[0]], e = g->cell_start[row + c1[0] + 1]; i < e; i++) {
                uint32_t t = g->cell_tri[i];
                const float *sp = g->sphere + (size_t)t * 4;
                double dx = p[0] - sp[0], dy = p[1] - sp[1], dz = p[2] - sp[2], br = sp[3] + q->bound;
                if (dx * dx + dy * dy + dz * dz > br * br)
                    continue;
                if (!near_visit(q, g->corner + (size_t)t * 3))
                    return false;
            }
        }
    return true;
}

/* Lowers the nearest distance from the cells around p, shell by shell,
 * before the first sweep sizes its box by it. That bound starts at the
 * source positions of the face's corners: a coarse face's corners stood for
 * points far from its centroid, and a box that wide takes in much of the
 * mesh. Only the bound changes, the sweep still finds the nearest triangle,
 * so the answer stays the same. */
static void near_seed_grid(const source_grid *g, near_query *q)
{
    int32_t c[3];
    for (int k = 0; k < 3; k++)
        c[k] = (int32_t)grid_coord(g, (float)q->p[k], k);
    q->sweep = 0;
    for (int32_t ring = 0; ring <= LOD_GRID_SEED_RINGS; ring++) {
        /* Nearer than the shell's inner side (or than a cell, to begin
         * with): what lies beyond is rarely nearer. */
        if (sqrt(q->best) <= (ring > 0 ? ring : 1) * (double)g->h)
            break;
        for (int32_t z = c[2] - ring; z <= c[2] + ring; z++) {
            for (int32_t y = c[1] - ring; y <= c[1] + ring; y++) {
                if (z < 0 || y < 0 || z >= (int32_t)g->dim[2] || y >= (int32_t)g->dim[1])
                    continue;
                bool side = z == c[2] - ring || z == c[2] + ring || y == c[1] - ring || y == c[1] + ring;
                for (int32_t x = c[0] - ring; x <= c[0] + ring; x += side ? 1 : 2 * ring) {
                    if (x < 0 || x >= (int32_t)g->dim[0])
                        continue;
                    uint32_t cell = ((uint32_t)z * g->dim[1] + (uint32_t)y) * g->dim[0] + (uint32_t)x;
                    for (uint32_t i = g->cell_start[cell]; i < g->cell_start[cell + 1]; i++)
                        near_visit(q, g->corner + (size_t)g->cell_tri[i] * 3);
                }
            }
        }
    }
}

/* The same sweep over every source triangle of a triangle mesh, without the
 * grid (cheaper for a query or two). Every point of a triangle lies within
 * the longer of its two edges at its first corner of that corner, so a
 * triangle whose first corner is farther than the bound plus the longest
 * such edge is passed over. */
static bool near_sweep_all(const lod *s, near_query *q)
{
    const uint32_t *v = s->src->indices;
    double reach = q->bound + s->longest_edge;
    for (uint32_t t = 0; t < s->src->face_count; t++, v += 3) {
        const float *a = q->pos + (size_t)v[0] * 3;
        double dx = q->p[0] - a[0], dy = q->p[1] - a[1], dz = q->p[2] - a[2];
        if (dx * dx + dy * dy + dz * dz > reach * reach)
            continue;
        if (!near_visit(q, v))
            return false;
        reach = q->bound + s->longest_edge;
    }
    return true;
}

/* Whether a face with (unnormalised) normal n and centroid c faces the same
 * way as the original surface nearest c. The source positions of `hint`
 * (the face's vertices) bound the search. Ties count against: when several
 * source triangles are (nearly) equally near, as at a crease, every one of
 * them must agree, since a comparison may pick any of them. One sweep finds
 * the nearest distance and the triangles within a hair of it (a second
 * asks them only when they were too many to keep). The answer depends
 * neither on the order the triangles are met in nor on whether the grid is
 * there. */
bool geo_lod_agrees_with_source_near(const lod *s, const float n[3], const float c[3], const uint32_t hint[3])
{
    near_query q = {.pos = s->src->positions, .p = {c[0], c[1], c[2]}, .n = {n[0], n[1], n[2]}, .best = INFINITY};
    for (int j = 0; j < 3; j++) {
        const float *ph = q.pos + (size_t)hint[j] * 3;
        double d[3] = {(double)ph[0] - q.p[0], (double)ph[1] - q.p[1], (double)ph[2] - q.p[2]};
        double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        q.best = d2 < q.best ? d2 : q.best;
    }
    q.nn = (double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2];
    if (!(q.nn > 0))
        return false;
    q.slack = LOD_BOUND_SLACK * s->diag + LOD_BOUND_SLACK_MIN;
    q.hair = LOD_TIE_ABSOLUTE * s->diag * s->diag;
    near_set_best(&q, q.best);
    if (s->grid) {
        near_seed_grid(s->grid, &q);
        q.kept = 0, q.overflow = false; /* the sweep meets them again */
    }
    q.sweep = 0;
    if (s->grid)
        near_sweep_grid(s->grid, &q);
    else
        near_sweep_all(s, &q);
    if (!q.overflow) {
        for (uint32_t i = 0; i < q.kept; i++)
            if (q.near_d2[i] <= q.limit && !near_agrees(&q, q.near[i]))
                return false;
        return true;
    }
    q.sweep = 1;
    return s->grid ? near_sweep_grid(s->grid, &q) : near_sweep_all(s, &q);
}


bool geo_lod_agrees_with_source_at(const lod *s, const double n[3], const double p[3], const float *pu,
                                   const float *pw, const uint32_t hint[3])
{
    float nf[3] = {(float)n[0], (float)n[1], (float)n[2]};
    float c[3];
    for (int k = 0; k < 3; k++)
        c[k] = ((float)p[k] + pu[k] + pw[k]) / 3;
    return geo_lod_agrees_with_source_near(s, nf, c, hint);
}

bool geo_lod_triangle_source(const lod *s)
{
    return geo_mesh_triangle_count(s->src) == s->src->face_count;
}

/* For near_sweep_all: how far a source triangle reaches from its first
 * corner, at most (the longer of the two edges there); false when there is
 * nothing to go by. */
bool geo_lod_measure_longest_edge(lod *s)
{
    const geo_mesh *m = s->src;
    float longest2 = 0;
    for (uint32_t t = 0; t < m->face_count; t++) {
        const uint32_t *v = m->indices + (size_t)t * 3;
        const float *a = m->positions + (size_t)v[0] * 3, *b = m->positions + (size_t)v[1] * 3,
                    *c = m->positions + (size_t)v[2] * 3;
        float e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, f[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        float ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2], ff = f[0] * f[0] + f[1] * f[1] + f[2] * f[2];
        float l2 = ee > ff ? ee : ff;
        longest2 = l2 > longest2 ? l2 : longest2;
    }
    /* Widened far past the rounding of the distances it bounds. */
    s->longest_edge = sqrt((double)longest2) * (1 + LOD_RADIUS_ROUNDING) + LOD_LONGEST_EDGE_SLACK * s->diag;
    return s->longest_edge > 0 && isfinite(s->longest_edge);
}

