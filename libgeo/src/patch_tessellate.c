/* Tessellation of bicubic Bézier patches (§8.12, §8.14): the driver that
 * plans step counts (uniform or adaptive), numbers the vertices from the
 * edge topology, evaluates each patch's grid and writes its vertices,
 * normals and cells straight into the output mesh. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "geo/patch.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/memory_limit.h"
#include "internal/mesh_build.h"
#include "internal/patch.h"

#define DEFAULT_MAX_VERTICES (1ull << 28) /* geo_tessellate_options.max_vertices = 0 */
#define MAX_CONTROL_COORDINATE 0x1p120 /* FLT_MAX / 2^8, for the float grid and derivatives */

geo_tessellate_options geo_tessellate_options_default(void)
{
    geo_tessellate_options o;
    memset(&o, 0, sizeof o);
    return o;
}

uint64_t geo_patch_set_estimate(const geo_patch_set *set, uint32_t level)
{
    uint64_t side = (uint64_t)level + 1;
    return geo_sat_mul(set->patch_count, geo_sat_mul(side, side));
}

/* Bytes a tessellation takes at its peak: the output mesh for `grid` grid
 * points (the vertices before welding, an upper bound on those after) and
 * `cells` cells, plus the working memory: the per-patch plan and edge
 * welder, one patch's grid and derivatives (`max_grid` points), and the
 * welded border's normal sums (`border` points at most). */
static uint64_t tessellation_bytes(const geo_tessellate_options *o, uint32_t patches, uint64_t grid, uint64_t cells,
                                   uint64_t max_grid, uint64_t border)
{
    bool normals = !o->no_normals;
    uint64_t per_vertex = 12 + (normals ? 12 : 0) + (o->uvs ? 8 : 0);
    uint64_t faces = geo_sat_mul(cells, o->quads ? 1 : 2), corners = geo_sat_mul(cells, o->quads ? 4 : 6);
    uint64_t b = geo_sat_mul(grid, per_vertex);
    b = geo_sat_mul_add(b, faces, 4);   /* face_offsets */
    b = geo_sat_mul_add(b, corners, 4); /* indices */
    b = geo_sat_mul_add(b, patches, 2 * 4 + 4 * 21 + 4); /* steps, edge welder */
    b = geo_sat_mul_add(b, max_grid, normals ? 36 : 12);  /* one patch's grid (and du, dv) */
    b = geo_sat_mul_add(b, border, (normals ? 24 : 0) + 1);
    return geo_sat_add(b, b / 32); /* the allocator's rounding and the pages it keeps: measured under 3% */
}

/* "level 16 on 32 patches would make 8,704 vertices and 16,384 triangles" */
static geo_status check_memory(const geo_tessellate_options *o, uint32_t patches, uint64_t grid, uint64_t cells,
                               uint64_t max_grid, uint64_t border)
{
    char how[64], v[32], f[32];
    if (o->tolerance > 0)
        snprintf(how, sizeof how, "tolerance %g", o->tolerance);
    else
        snprintf(how, sizeof how, "level %u", o->level);
    return geo_check_memory(tessellation_bytes(o, patches, grid, cells, max_grid, border), o->memory_limit,
                            "tessellate: %s on %u patches would make %s vertices and %s %s", how, patches,
                            geo_count_text(grid, v, sizeof v),
                            geo_count_text(geo_sat_mul(cells, o->quads ? 1 : 2), f, sizeof f),
                            o->quads ? "quads" : "triangles");
}

/* Vertex ids of one patch's grid points: the border from the edge_welder (or
 * the patch's own block), the interior as ibase + k * istride + i. */
typedef struct patch_ids {
    uint32_t nu, nv;
    const uint32_t *row0, *row_last, *col0, *col_last; /* k = 0, k = nv (nu+1 each); i = 0, i = nu (nv+1 each) */
    int64_t ibase, istride;
    bool all_distinct; /* unwelded: every cell has four distinct corners */
} patch_ids;

static uint32_t vertex_at(const patch_ids *g, uint32_t i, uint32_t k)
{
    if (k == 0)
        return g->row0[i];
    if (k == g->nv)
        return g->row_last[i];
    if (i == 0)
        return g->col0[k];
    if (i == g->nu)
        return g->col_last[k];
    return (uint32_t)(g->ibase + (int64_t)k * g->istride + i);
}

/* The patch's cells row by row; a cell whose corners are all interior (or
 * all distinct, unwelded) is written straight from the index arithmetic,
 * the others go through mesh_writer_cell. Counts only when b->mesh is NULL. */
static void emit_cells(mesh_writer *b, const patch_ids *g, bool flip)
{
    uint32_t nu = g->nu, nv = g->nv, per = b->split_quads ? 2 : 1, corners = b->split_quads ? 6 : 4;
    for (uint32_t k = 0; k < nv; k++) {
        uint32_t lo = 0, hi = 0; /* [lo, hi): the fast cells of this row */
        if (g->all_distinct) {
            hi = nu;
        } else if (k > 0 && k + 1 < nv && nu > 2) {
            lo = 1;
            hi = nu - 1;
        }
        for (uint32_t i = 0; i < nu; i++) {
            if (i == lo && hi > lo) {
                if (!b->mesh) {
                    b->nf += (hi - lo) * per;
                    b->ni += (hi - lo) * corners;
                } else {
                    uint32_t *idx = b->mesh->indices + b->ni, *off = b->mesh->face_offsets + b->nf + 1;
                    uint32_t o = (uint32_t)b->ni;
                    uint32_t a = (uint32_t)(g->ibase + (int64_t)k * g->istride), up = (uint32_t)g->istride;
                    for (uint32_t q = lo; q < hi; q++) {
                        /* (u, v) order: du x dv is the face normal's direction */
                        uint32_t c0 = a + q, c1 = a + q + 1, c2 = a + up + q + 1, c3 = a + up + q;
                        if (flip) {
                            uint32_t t = c1;
                            c1 = c3;
                            c3 = t;
                        }
                        if (b->split_quads) {
                            idx[0] = c0, idx[1] = c1, idx[2] = c2, idx[3] = c0, idx[4] = c2, idx[5] = c3;
                            off[0] = o + 3, off[1] = o + 6;
                            idx += 6, off += 2, o += 6;
                        } else {
                            idx[0] = c0, idx[1] = c1, idx[2] = c2, idx[3] = c3;
                            off[0] = o + 4;
                            idx += 4, off += 1, o += 4;
                        }
                    }
                    b->nf += (hi - lo) * per;
                    b->ni = o;
                }
                i = hi - 1;
                continue;
            }
            uint32_t c[4] = {vertex_at(g, i, k), vertex_at(g, i + 1, k), vertex_at(g, i + 1, k + 1),
                             vertex_at(g, i, k + 1)};
            if (flip) {
                uint32_t t = c[1];
                c[1] = c[3];
                c[3] = t;
            }
            mesh_writer_cell(b, c, 4);
        }
    }
}

/* Border and interior ids of patch p (ids: 2 (nu+1) + 2 (nv+1) scratch). */
static void patch_ids_init(patch_ids *g, const edge_welder *w, uint32_t p, uint32_t nu, uint32_t nv, uint32_t block_first,
                           uint32_t *ids)
{
    uint32_t *r0 = ids, *r1 = r0 + nu + 1, *c0 = r1 + nu + 1, *c1 = c0 + nv + 1;
    g->nu = nu;
    g->nv = nv;
    g->row0 = r0;
    g->row_last = r1;
    g->col0 = c0;
    g->col_last = c1;
    g->all_distinct = w == NULL;
    if (w) {
        geo_edge_welder_ids(w, p, 0, nu, r0);
        geo_edge_welder_ids(w, p, 1, nu, r1);
        geo_edge_welder_ids(w, p, 2, nv, c0);
        geo_edge_welder_ids(w, p, 3, nv, c1);
        g->istride = (int64_t)nu - 1;
        g->ibase = (int64_t)w->interior_first[p] - g->istride - 1;
    } else {
        uint32_t cols = nu + 1;
        for (uint32_t i = 0; i <= nu; i++) {
            r0[i] = block_first + i;
            r1[i] = block_first + nv * cols + i;
        }
        for (uint32_t k = 0; k <= nv; k++) {
            c0[k] = block_first + k * cols;
            c1[k] = block_first + k * cols + nu;
        }
        g->istride = cols;
        g->ibase = block_first;
    }
}

/* Unit normal of grid point i of row k from the partial derivatives, as
 * geo_patch_unit_normal gives it (its inner fallback where they vanish); true when
 * it took the fallback. */
static bool normal_exact(const double *cp, const float *a, const float *c, uint32_t i, uint32_t k, uint32_t nu,
                         uint32_t nv, double scale2, double sign, float *out)
{
    double x = (double)a[1] * c[2] - (double)a[2] * c[1], y = (double)a[2] * c[0] - (double)a[0] * c[2],
           z = (double)a[0] * c[1] - (double)a[1] * c[0];
    double len2 = x * x + y * y + z * z;
    if (len2 > 1e-20 * scale2 * scale2) {
        double inv = 1.0 / sqrt(len2);
        out[0] = (float)(sign * (x * inv));
        out[1] = (float)(sign * (y * inv));
        out[2] = (float)(sign * (z * inv));
        return false;
    }
    double da[3] = {a[0], a[1], a[2]}, dc[3] = {c[0], c[1], c[2]}, n[3];
    geo_patch_unit_normal(cp, (double)i / nu, (double)k / nv, da, dc, scale2, n);
    out[0] = (float)(sign * n[0]);
    out[1] = (float)(sign * n[1]);
    out[2] = (float)(sign * n[2]);
    return true;
}

#if defined(__SSE2__)
/* x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3 -> x0..x3, y0..y3, z0..z3 and back. */
static void xyz4_split(const float *p, __m128 *x, __m128 *y, __m128 *z)
{
    __m128 a0 = _mm_loadu_ps(p), a1 = _mm_loadu_ps(p + 4), a2 = _mm_loadu_ps(p + 8);
    __m128 u = _mm_shuffle_ps(a1, a2, _MM_SHUFFLE(0, 1, 0, 2));
    *x = _mm_shuffle_ps(a0, u, _MM_SHUFFLE(2, 0, 3, 0));
    __m128 p01 = _mm_shuffle_ps(a0, a1, _MM_SHUFFLE(0, 0, 1, 1)), q01 = _mm_shuffle_ps(a1, a2, _MM_SHUFFLE(2, 2, 3, 3));
    *y = _mm_shuffle_ps(p01, q01, _MM_SHUFFLE(2, 0, 2, 0));
    __m128 p02 = _mm_shuffle_ps(a0, a1, _MM_SHUFFLE(1, 1, 2, 2));
    *z = _mm_shuffle_ps(p02, a2, _MM_SHUFFLE(3, 0, 2, 0));
}

static void xyz4_join(__m128 x, __m128 y, __m128 z, float *p)
{
    __m128 xy_lo = _mm_unpacklo_ps(x, y), zx = _mm_shuffle_ps(z, x, _MM_SHUFFLE(1, 1, 0, 0));
    __m128 yz = _mm_shuffle_ps(y, z, _MM_SHUFFLE(1, 1, 1, 1)), xy_hi = _mm_unpackhi_ps(x, y);
    __m128 zx3 = _mm_shuffle_ps(z, x, _MM_SHUFFLE(3, 3, 2, 2)), yz3 = _mm_shuffle_ps(y, z, _MM_SHUFFLE(3, 3, 3, 3));
    _mm_storeu_ps(p, _mm_shuffle_ps(xy_lo, zx, _MM_SHUFFLE(2, 0, 1, 0)));
    _mm_storeu_ps(p + 4, _mm_shuffle_ps(yz, xy_hi, _MM_SHUFFLE(1, 0, 2, 0)));
    _mm_storeu_ps(p + 8, _mm_shuffle_ps(zx3, yz3, _MM_SHUFFLE(2, 0, 2, 0)));
}
#endif

/* Unit normals of grid points i0..i1-1 of row k; returns how many took
 * geo_patch_unit_normal's fallback. Four points at a time in float where the
 * derivatives are far from parallel (an angle over 0.57 degrees keeps the
 * float cross product's cancellation error under 1e-5 of its length); the
 * rest, where the fallback may apply, exactly in double. */
static uint32_t normals_row(const double *cp, const float *du, const float *dv, uint32_t k, uint32_t i0, uint32_t i1,
                            uint32_t nu, uint32_t nv, double scale2, double sign, float *out)
{
    size_t row = (size_t)k * (nu + 1);
    uint32_t degenerate = 0, i = i0;
#if defined(__SSE2__)
    double small = 1e-20 * scale2 * scale2;
    /* float's range: below it the double path decides */
    __m128 floor2 = _mm_set1_ps(small > 1e-30 ? (float)(small * 4) : 1e-30f);
    __m128 rel = _mm_set1_ps(1e-4f), sgn = _mm_set1_ps((float)sign);
    for (; i + 4 <= i1; i += 4, out += 12) {
        __m128 ax, ay, az, cx, cy, cz;
        xyz4_split(du + (row + i) * 3, &ax, &ay, &az);
        xyz4_split(dv + (row + i) * 3, &cx, &cy, &cz);
        __m128 nx = _mm_sub_ps(_mm_mul_ps(ay, cz), _mm_mul_ps(az, cy));
        __m128 ny = _mm_sub_ps(_mm_mul_ps(az, cx), _mm_mul_ps(ax, cz));
        __m128 nz = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
        __m128 len2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(nx, nx), _mm_mul_ps(ny, ny)), _mm_mul_ps(nz, nz));
        __m128 a2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(ax, ax), _mm_mul_ps(ay, ay)), _mm_mul_ps(az, az));
        __m128 c2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(cx, cx), _mm_mul_ps(cy, cy)), _mm_mul_ps(cz, cz));
        __m128 good = _mm_and_ps(_mm_cmpgt_ps(len2, floor2), _mm_cmpgt_ps(len2, _mm_mul_ps(rel, _mm_mul_ps(a2, c2))));
        __m128 inv = _mm_div_ps(sgn, _mm_sqrt_ps(len2));
        xyz4_join(_mm_mul_ps(nx, inv), _mm_mul_ps(ny, inv), _mm_mul_ps(nz, inv), out);
        int mask = _mm_movemask_ps(good);
        for (int q = 0; q < 4 && mask != 15; q++)
            if (!(mask >> q & 1))
                degenerate += normal_exact(cp, du + (row + i + q) * 3, dv + (row + i + q) * 3, i + q, k, nu, nv,
                                           scale2, sign, out + q * 3);
    }
#endif
    for (; i < i1; i++, out += 3)
        degenerate += normal_exact(cp, du + (row + i) * 3, dv + (row + i) * 3, i, k, nu, nv, scale2, sign, out);
    return degenerate;
}

/* One tessellation's working state, from the plan to the finished mesh;
 * every block comes from the patch set's allocator. */
typedef struct tessellation {
    const geo_patch_set *set;
    geo_tessellate_options o;
    bool normals, weld;
    double sign; /* -1 when flipped */
    geo_tessellate_stats st;
    /* the plan */
    uint32_t *steps; /* (nu, nv) per patch */
    uint64_t total, max_grid; /* grid points before welding: all patches, the largest */
    /* vertex numbering and the output */
    edge_welder w;
    mesh_writer b;
    uint32_t vertex_count;
    /* per-patch scratch, sized for the largest patch */
    size_t id_bytes, grid_bytes, row_bytes;
    uint32_t *ids;
    float *pos, *du, *dv, *row_normals;
    fd_plan *plan;
} tessellation;

static void tessellation_free(tessellation *t)
{
    const geo_allocator *a = t->set->allocator;
    geo_free(a, t->plan, sizeof *t->plan);
    geo_free(a, t->pos, t->grid_bytes);
    geo_free(a, t->du, t->grid_bytes);
    geo_free(a, t->dv, t->grid_bytes);
    geo_free(a, t->row_normals, t->row_bytes);
    geo_free(a, t->ids, t->id_bytes);
    geo_free(a, t->steps, (size_t)t->set->patch_count * 2 * sizeof(uint32_t));
    geo_edge_welder_free(&t->w);
    geo_mesh_writer_free(&t->b);
}

/* The options and control points are usable, and a uniform level stays
 * within the vertex limit: refused before anything big is allocated. */
static geo_status check_request(const tessellation *t, uint64_t *limit)
{
    const geo_tessellate_options *o = &t->o;
    const geo_patch_set *set = t->set;
    *limit = o->max_vertices ? o->max_vertices : DEFAULT_MAX_VERTICES;
    if (*limit > UINT32_MAX) /* 32-bit indices */
        *limit = UINT32_MAX;
    bool adaptive = o->tolerance > 0;
    if (!(o->tolerance >= 0) || !isfinite(o->tolerance))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "tessellate: tolerance must be a finite value >= 0");
    if (!adaptive && o->level == 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "tessellate: level must be at least 1");
    if (set->patch_count == 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "tessellate: no patches");
    /* The grid, its forward differences and the partial derivatives are
     * float: a difference of control points, times the cubic's 3 and the
     * differencing's sums, reaches some 64 times the largest coordinate. */
    for (uint64_t i = 0; i < (uint64_t)set->patch_count * 48; i++) {
        if (!isfinite(set->control[i]))
            return geo_fail(GEO_ERR_INVALID_DATA, "tessellate: patch %llu has a non-finite control point",
                            (unsigned long long)(i / 48));
        if (fabs(set->control[i]) > MAX_CONTROL_COORDINATE)
            return geo_fail(GEO_ERR_INVALID_DATA,
                            "tessellate: patch %llu has a control point coordinate %g, beyond the %g float "
                            "tessellation can take; scale the patches down",
                            (unsigned long long)(i / 48), set->control[i], MAX_CONTROL_COORDINATE);
    }
    if (!adaptive) {
        /* the uniform plan is known from the level: its estimate before any allocation */
        uint64_t side = (uint64_t)o->level + 1, n = set->patch_count;
        geo_status s = check_memory(o, set->patch_count, geo_patch_set_estimate(set, o->level),
                                    geo_sat_mul(n, geo_sat_mul(o->level, o->level)), geo_sat_mul(side, side),
                                    geo_sat_mul(n, geo_sat_mul(4, side)));
        if (s)
            return s;
    }
    if (!adaptive && geo_patch_set_estimate(set, o->level) > *limit)
        return geo_fail(GEO_ERR_LIMIT,
                        "tessellate: level %u gives %llu vertices for %u patches (limit %llu); use a lower level",
                        o->level, (unsigned long long)geo_patch_set_estimate(set, o->level), set->patch_count,
                        (unsigned long long)*limit);
    return GEO_OK;
}

/* Step counts per patch direction: the level everywhere, or the adaptive
 * plan capped by the level (256 by default); their range into the stats,
 * and the total checked against the limit. */
static geo_status plan_steps(tessellation *t, uint64_t limit)
{
    const geo_patch_set *set = t->set;
    bool adaptive = t->o.tolerance > 0;
    uint32_t cap = adaptive ? (t->o.level ? t->o.level : 256) : t->o.level;
    t->steps = geo_alloc(set->allocator, (size_t)set->patch_count * 2 * sizeof(uint32_t));
    if (!t->steps)
        return geo_fail_oom();
    geo_status s = GEO_OK;
    if (adaptive)
        s = geo_patch_plan_adaptive(set, t->o.tolerance, cap, t->steps);
    else
        for (uint32_t i = 0; i < set->patch_count * 2; i++)
            t->steps[i] = t->o.level;
    t->st.min_steps = UINT32_MAX;
    uint64_t cells = 0, border = 0;
    for (uint32_t p = 0; p < set->patch_count && !s; p++) {
        const uint32_t *st = t->steps + 2 * p;
        uint64_t g = ((uint64_t)st[0] + 1) * ((uint64_t)st[1] + 1);
        t->total = geo_sat_add(t->total, g);
        cells = geo_sat_add(cells, (uint64_t)st[0] * st[1]);
        border = geo_sat_add(border, 2 * ((uint64_t)st[0] + st[1] + 2));
        t->max_grid = g > t->max_grid ? g : t->max_grid;
        for (int d = 0; d < 2; d++) {
            t->st.min_steps = st[d] < t->st.min_steps ? st[d] : t->st.min_steps;
            t->st.max_steps = st[d] > t->st.max_steps ? st[d] : t->st.max_steps;
        }
    }
    /* the adaptive plan is known only now; the uniform one was checked before */
    if (!s && adaptive)
        s = check_memory(&t->o, set->patch_count, t->total, cells, t->max_grid, border);
    if (!s && t->total > limit)
        s = geo_fail(GEO_ERR_LIMIT, "tessellate: tolerance %g needs %llu vertices (limit %llu)", t->o.tolerance,
                     (unsigned long long)t->total, (unsigned long long)limit);
    return s;
}

/* One patch's grid, derivatives and border ids, reused by every patch. */
static geo_status scratch_init(tessellation *t)
{
    const geo_allocator *a = t->set->allocator;
    bool fd = t->o.method == GEO_EVAL_FORWARD_DIFFERENCE;
    /* total <= limit <= 2^32 here, so these sizes cannot overflow */
    t->id_bytes = ((size_t)t->st.max_steps + 1) * 4 * sizeof(uint32_t);
    t->grid_bytes = (size_t)t->max_grid * 3 * sizeof(float);
    t->row_bytes = ((size_t)t->st.max_steps + 1) * 3 * sizeof(float);
    t->ids = geo_alloc(a, t->id_bytes);
    t->pos = geo_alloc(a, t->grid_bytes);
    t->du = t->normals ? geo_alloc(a, t->grid_bytes) : NULL;
    t->dv = t->normals ? geo_alloc(a, t->grid_bytes) : NULL;
    t->row_normals = t->normals ? geo_alloc(a, t->row_bytes) : NULL;
    t->plan = fd ? geo_alloc(a, sizeof *t->plan) : NULL;
    if (!t->ids || !t->pos || (t->normals && (!t->du || !t->dv || !t->row_normals)) || (fd && !t->plan))
        return geo_fail_oom();
    return GEO_OK;
}

/* Exact face and corner counts: the cell pass without a mesh. */
static geo_status count_cells(tessellation *t)
{
    patch_ids g;
    for (uint32_t p = 0, first = 0; p < t->set->patch_count; p++) {
        uint32_t nu = t->steps[2 * p], nv = t->steps[2 * p + 1];
        patch_ids_init(&g, t->weld ? &t->w : NULL, p, nu, nv, first, t->ids);
        first += (nu + 1) * (nv + 1);
        emit_cells(&t->b, &g, t->o.flip);
    }
    if (t->b.ni > UINT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "tessellate: %llu face corners exceed the 32-bit limit",
                        (unsigned long long)t->b.ni);
    return GEO_OK;
}

/* The grid of one patch into pos and, for normals, its partial derivatives
 * into du and dv. */
static void evaluate_grid(tessellation *t, uint32_t p, const double *cp, uint32_t nu, uint32_t nv)
{
    uint32_t cols = nu + 1;
    if (t->o.method == GEO_EVAL_FORWARD_DIFFERENCE) {
        /* adaptive step counts change from patch to patch; uniform ones never */
        if (p == 0 || nu != t->plan->wu.n || nv != t->plan->wv->n)
            geo_fd_plan_init(t->plan, nu, nv);
        geo_patch_grid_fd(t->plan, cp, t->pos, t->du, t->dv);
        return;
    }
    geo_patch_grid_direct(cp, nu, nv, t->o.method, t->pos);
    geo_patch_grid_edges(cp, nu, nv, t->pos);
    if (t->normals)
        for (uint32_t k = 0; k <= nv; k++)
            for (uint32_t i = 0; i <= nu; i++) {
                double pp[3], a[3], c[3];
                geo_patch_eval_direct(cp, (double)i / nu, (double)k / nv, pp, a, c);
                for (int d = 0; d < 3; d++) {
                    t->du[((size_t)k * cols + i) * 3 + d] = (float)a[d];
                    t->dv[((size_t)k * cols + i) * 3 + d] = (float)c[d];
                }
            }
}

/* The rows' own points (interior; all of them unwelded) straight into the mesh. */
static void write_interior(tessellation *t, const double *cp, const patch_ids *g, double scale2)
{
    geo_mesh *m = t->b.mesh;
    uint32_t nu = g->nu, nv = g->nv, cols = nu + 1;
    uint32_t k0 = t->weld ? 1 : 0, k1 = t->weld ? nv : nv + 1, i0 = t->weld ? 1 : 0, i1 = t->weld ? nu : nu + 1;
    for (uint32_t k = k0; k < k1 && i1 > i0; k++) {
        size_t v = (size_t)(g->ibase + (int64_t)k * g->istride + i0);
        memcpy(m->positions + v * 3, t->pos + ((size_t)k * cols + i0) * 3, (size_t)(i1 - i0) * 12);
        if (t->normals)
            t->st.degenerate_normals +=
                normals_row(cp, t->du, t->dv, k, i0, i1, nu, nv, scale2, t->sign, m->normals + v * 3);
        if (t->o.uvs)
            for (uint32_t i = i0; i < i1; i++) {
                m->uvs[(v + i - i0) * 2] = (float)i / nu;
                m->uvs[(v + i - i0) * 2 + 1] = (float)k / nv;
            }
    }
}

/* Welded border points in grid order, so the first to reach a vertex is the grid's first. */
static void write_border(tessellation *t, const double *cp, const patch_ids *g, double scale2)
{
    uint32_t nu = g->nu, nv = g->nv, cols = nu + 1;
    for (uint32_t k = 0; k <= nv; k++) {
        bool full = k == 0 || k == nv;
        for (uint32_t i = 0; i <= nu; i = full || i == nu ? i + 1 : nu) {
            float *nf = t->row_normals, uv[2] = {(float)i / nu, (float)k / nv};
            if (t->normals)
                t->st.degenerate_normals += normals_row(cp, t->du, t->dv, k, i, i + 1, nu, nv, scale2, t->sign, nf);
            mesh_writer_vertex(&t->b, vertex_at(g, i, k), t->pos + ((size_t)k * cols + i) * 3,
                               t->normals ? nf : NULL, t->o.uvs ? uv : NULL);
        }
    }
}

/* Patch p, whose unwelded grid block starts at vertex block_first. */
static void tessellate_patch(tessellation *t, uint32_t p, uint32_t block_first)
{
    const double *cp = t->set->control + (size_t)p * 48;
    uint32_t nu = t->steps[2 * p], nv = t->steps[2 * p + 1];
    evaluate_grid(t, p, cp, nu, nv);
    t->st.points_evaluated += (uint64_t)(nu + 1) * (nv + 1);
    double scale2 = t->normals ? geo_patch_scale2(cp) : 0;
    patch_ids g;
    patch_ids_init(&g, t->weld ? &t->w : NULL, p, nu, nv, block_first, t->ids);
    write_interior(t, cp, &g, scale2);
    if (t->weld)
        write_border(t, cp, &g, scale2);
    emit_cells(&t->b, &g, t->o.flip);
}

geo_status geo_patch_set_tessellate(const geo_patch_set *set, const geo_tessellate_options *options, geo_mesh **out,
                                    geo_tessellate_stats *stats)
{
    *out = NULL;
    tessellation t;
    memset(&t, 0, sizeof t);
    t.set = set;
    t.o = options ? *options : geo_tessellate_options_default();
    t.normals = !t.o.no_normals;
    t.weld = !t.o.no_weld;
    t.sign = t.o.flip ? -1.0 : 1.0;
    t.b.split_quads = !t.o.quads;
    uint64_t limit;
    /* check the options and the control points */
    geo_status s = check_request(&t, &limit);
    if (s)
        return s;
    /* step counts per patch: uniform, or adaptive from the flatness bound */
    s = plan_steps(&t, limit);
    if (s) {
        tessellation_free(&t);
        return s;
    }
    double t0 = geo_cpu_seconds();
    /* scratch for the largest patch */
    s = scratch_init(&t);
    /* vertex numbering from the shared edges and corners */
    if (!s && t.weld)
        s = geo_edge_welder_init(&t.w, set, t.steps);
    t.vertex_count = t.weld ? t.w.vertex_count : (uint32_t)t.total;
    /* exact face and corner counts, then the mesh at its final size */
    if (!s)
        s = count_cells(&t);
    if (!s)
        s = geo_mesh_writer_init(&t.b, set->allocator, t.vertex_count, t.weld ? t.w.border_vertices : 0, t.normals,
                                 t.o.uvs);
    /* each patch: grid, interior and border vertices, cells */
    for (uint32_t p = 0, first = 0; p < set->patch_count && !s; p++) {
        tessellate_patch(&t, p, first);
        first += (t.steps[2 * p] + 1) * (t.steps[2 * p + 1] + 1);
    }
    /* border normals normalised; the mesh handed over */
    geo_mesh *m = NULL;
    if (!s)
        s = geo_mesh_writer_finish(&t.b, t.vertex_count, &m);
    t.st.seconds = geo_cpu_seconds() - t0;
    t.st.degenerate_faces_dropped = t.b.degenerate_faces;
    geo_tessellate_stats st = t.st;
    tessellation_free(&t);
    if (s)
        return s;
    st.vertices = m->vertex_count;
    st.faces = m->face_count;
    if (stats)
        *stats = st;
    *out = m;
    return GEO_OK;
}
