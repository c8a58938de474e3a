/* The simplifier's working state and the contract between its files
 * (book §13.8; Garland & Heckbert 1997):
 *
 *   quadric.c      quadrics, attribute quadrics and edge costs (with the AVX batch)
 *   options.c      the option rules shared with the peers (lod_options.h)
 *   setup.c        geo_lod_init: the state built from a mesh, step by step
 *   topology.h     link condition and orientation tests of a collapse (inline into loop.c)
 *   loop.c         the collapse loop: one collapse, and geo_lod_run_until's passes
 *   repair.c       fold repair of the result against the source
 *   source_grid.c  the nearest-surface search over the source
 *   progressive.c  progressive meshes (Hoppe 1996) built from the collapses
 *   pm_file.c      the .pm text format, written and read
 *   lod.c          the public entry points
 *   lod_peer.c     the peer simplifiers behind the same options (geo/lod_peer.h)
 *
 * Working state: triangles as index triples, per-vertex quadrics, and per
 * vertex a singly linked list of the corners that use it (so a collapse
 * re-points b's corners to a in O(degree)). Collapses run in passes: every
 * edge is costed and the edges sorted by cost once per pass (see geo_lod_run_until). */
#ifndef GEO_LOD_STATE_H
#define GEO_LOD_STATE_H

#include <float.h>
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "geo/lod.h"
#include "internal/alloc.h"

#define NONE UINT32_MAX

/* ---- tolerances and limits ---------------------------------------------- */

/* Quadrics and costs. */
/* A 3x3 system whose determinant is below this times its scale cubed has a line or plane of minima. */
#define LOD_SINGULAR_DETERMINANT 1e-9
/* Squared reach of an optimum: within one edge length of the midpoint, 2 (o - mid) against the edge. */
#define LOD_OPTIMUM_REACH2 4
/* Weight sums below this are noise; the error's RMS divides by at least this much. */
#define LOD_WEIGHT_FLOOR 1e-300

/* Set-up. */
/* Attribute ranges below this (a constant attribute) count as this. */
#define LOD_ATTRIBUTE_RANGE_MIN 1e-6
/* Boundary constraint planes weigh this much by default (border_weight 0), as meshoptimizer's. */
#define LOD_BORDER_WEIGHT_DEFAULT 10
/* Down to 1/32 of the input every face weighs the same; coarser targets weigh planes by area
 * (creases and thin parts are cut otherwise; see set_face_quadrics). Also the level below which
 * geo_lod_repair_folds tests every face. */
#define LOD_UNIFORM_WEIGHT_DIVISOR 32
/* Seam detection hashes positions with FNV-1a (offset basis and prime). */
#define LOD_FNV_OFFSET 1469598103934665603ull
#define LOD_FNV_PRIME 1099511628211ull

/* Orientation tests. */
/* A triangle whose squared normal shrinks below this fraction of its old one degenerates. */
#define LOD_DEGENERATE_AREA2 1e-12f
/* A face's uv area may not shrink below this fraction of its old one (nor
 * change sign): a face squeezed to a line in the atlas stretches its texels
 * without bound. */
#define LOD_UV_AREA_KEEP 1e-2
/* A face's texture stretch (|Ss|² + |St|²) may not grow more than this
 * factor (16 in the stretch itself) in one collapse, unless it stays within
 * that of an isometric map: faces stretched over thin uv triangles dominate
 * the L2 stretch. Chosen on bench/run lod's textured table: at 16 and 64 the
 * Hausdorff distance of armadillo-sph at 10% rose above gltfpack's (0.0046
 * and 0.0049 against 0.0043), at 4 coarse levels stopped short. */
#define LOD_UV_STRETCH_GROWTH 256.0
/* Faces stretched more than this (|Ss|² + |St|² over an isometric map's;
 * 100x in the stretch itself) are collapsed away once the loop is done.
 * Chosen on the textured table: at 10^3 armadillo_seam's Hausdorff
 * distance at 10% grows by a fifth. */
#define LOD_UV_STRETCH_EXTREME 1e4
/* Cosine² of 60°: a face further than that from a corner's original normal is suspicious. */
#define LOD_SUSPICIOUS_COS2 0.25f

/* The collapse loop. */
/* A pass takes collapses up to this many times the cost of the one at its goal. */
#define LOD_PASS_COST_FACTOR 1.5f
/* A rescue pass (all candidates under the limit refused) takes 1/16 of its goal, whatever the cost. */
#define LOD_RESCUE_DIVISOR 16

/* Fold repair. */
/* Rounds of deep collapses after the loop gave up short of the target. */
#define LOD_DEEP_ROUNDS 16
/* Rounds of repairs over the faces still folded. */
#define LOD_REPAIR_ROUNDS 4
/* A vertex with at most this many faces loses too much to a diagonal swap. */
#define LOD_SWAP_MIN_FACES 3
/* move_repairs tries each aim at full, 3/4, 1/2 and 1/4 of the way. */
#define LOD_MOVE_STEPS 4
#define LOD_MOVE_STEP 0.25f

/* The nearest-surface search (source_grid.c). */
/* A query keeps this many triangles tied for nearest before it needs a second sweep. */
enum { NEAR_KEEP = 32 };
/* Ties: triangles within this relative distance² of the nearest count as nearest too (the "hair"),
 * since a comparison may pick any of them... */
#define LOD_TIE_RELATIVE 1e-4
/* ...plus this fraction of the diagonal², so that ties at zero distance are kept. */
#define LOD_TIE_ABSOLUTE 1e-14
/* Bounds are widened by this fraction of the diagonal (the "slack"), far above float rounding... */
#define LOD_BOUND_SLACK 1e-6
/* ...and at least this, for a diagonal of zero. */
#define LOD_BOUND_SLACK_MIN 1e-30
/* A source triangle agrees when the cosine to the query normal exceeds this (perpendicular counts against). */
#define LOD_AGREE_COS 1e-4
/* Radii (balls, reach, longest edge) are rounded up by this factor, past the ulps their floats may be off
 * (the float spelling for the float radii: a double would round them differently). */
#define LOD_RADIUS_ROUNDING 1e-5
#define LOD_RADIUS_ROUNDING_F 1e-5f
/* The longest edge is also widened by this fraction of the diagonal. */
#define LOD_LONGEST_EDGE_SLACK 1e-6
/* The grid's cells: a box side is at least this (flat or empty meshes)... */
#define LOD_GRID_MIN_EXTENT 1e-30
/* ...at most this many cells along each axis... */
#define LOD_GRID_MAX_DIM 1024
/* ...cells about twice a typical triangle's side (from the mean area)... */
#define LOD_GRID_CELL_SIDES 2
/* ...and at most about two cells per triangle. */
#define LOD_GRID_CELLS_PER_TRIANGLE 2.0
/* ...whatever the rules above give, never more than this many per triangle (plus LOD_GRID_MIN_CELLS). */
#define LOD_GRID_MAX_CELLS_PER_TRIANGLE 8.0
#define LOD_GRID_MIN_CELLS 64.0
/* Slabs of cells are widened by this fraction of a cell, for the rounding of the binning. */
#define LOD_GRID_SLAB_MARGIN 1e-3
/* Shells of cells around the centroid that seed a query's bound. */
#define LOD_GRID_SEED_RINGS 3

/* Sorting and memory. */
enum {
    /* The counting sorts' digit: 2048 counters stay in the L1 cache. */
    LOD_RADIX_BITS = 11,
    LOD_RADIX_SIZE = 1 << LOD_RADIX_BITS,
    LOD_RADIX_MASK = LOD_RADIX_SIZE - 1,
    /* sort_by_cost's low digit starts at bit 9 of a float cost, so its two digits cover bits 9-30
     * (exponent and 14 bits of mantissa; the sign is 0). */
    LOD_COST_SORT_SHIFT = 9,
    /* Prefetch distances (in loop iterations) of the walks over scattered vertex data: far enough
     * ahead for the fetch to land, near enough that it is still cached when used. */
    LOD_PREFETCH_NEAR = 8,
    LOD_PREFETCH_FAR = 16,
    LOD_PREFETCH_CORNERS = 32,
    /* A quadric (88 bytes) spans two cache lines of this size. */
    LOD_CACHE_LINE = 64
};

/* ---- quadrics ----------------------------------------------------------- */

/* Symmetric 4x4 quadric [A b; b' c] of the squared distances to a set of
 * planes, plus the planes' total weight (to turn cost into a distance). */
typedef struct quadric {
    double a00, a01, a02, a11, a12, a22, b0, b1, b2, c, w;
} quadric;
_Static_assert(offsetof(quadric, w) == 10 * sizeof(double), "quadric_sum adds the ten terms in pairs");

static inline void quadric_add_plane(quadric *q, double nx, double ny, double nz, double d, double w)
{
    q->a00 += w * nx * nx;
    q->a01 += w * nx * ny;
    q->a02 += w * nx * nz;
    q->a11 += w * ny * ny;
    q->a12 += w * ny * nz;
    q->a22 += w * nz * nz;
    q->b0 += w * nx * d;
    q->b1 += w * ny * d;
    q->b2 += w * nz * d;
    q->c += w * d * d;
    q->w += w;
}

static inline void quadric_sum(quadric *out, const quadric *x, const quadric *y)
{
#if defined(__SSE2__)
    /* The same eleven additions, two a time: sums run for every face
     * corner and every collapse. */
    const char *a = (const char *)x, *b = (const char *)y;
    char *o = (char *)out;
    for (size_t at = 0; at < offsetof(quadric, w); at += sizeof(__m128d))
        _mm_storeu_pd((double *)(o + at),
                      _mm_add_pd(_mm_loadu_pd((const double *)(a + at)), _mm_loadu_pd((const double *)(b + at))));
    out->w = x->w + y->w;
#else
    out->a00 = x->a00 + y->a00;
    out->a01 = x->a01 + y->a01;
    out->a02 = x->a02 + y->a02;
    out->a11 = x->a11 + y->a11;
    out->a12 = x->a12 + y->a12;
    out->a22 = x->a22 + y->a22;
    out->b0 = x->b0 + y->b0;
    out->b1 = x->b1 + y->b1;
    out->b2 = x->b2 + y->b2;
    out->c = x->c + y->c;
    out->w = x->w + y->w;
#endif
}

static inline double quadric_eval(const quadric *q, double x, double y, double z)
{
    double e = q->a00 * x * x + q->a11 * y * y + q->a22 * z * z +
               2 * (q->a01 * x * y + q->a02 * x * z + q->a12 * y * z) +
               2 * (q->b0 * x + q->b1 * y + q->b2 * z) + q->c;
    return e > 0 ? e : 0;
}

/* ---- working state ------------------------------------------------------ */

/* What locked[v] holds: a free vertex (0), one that never moves, one on a
 * seam, which moves only along it together with its twin, or one inside a
 * boundary between two materials whose faces share it, which moves only
 * along that boundary (setup.c). */
enum { LOD_LOCKED = 1, LOD_SEAM = 2, LOD_MATERIAL = 3 };

typedef struct candidate {
    float cost;
    uint32_t a, b;
    uint32_t stamp; /* the clock when costed: a vertex changed since is stale */
} candidate;

/* Corner j's successor and predecessor in its triangle: table look-ups
 * rather than conditionals, which the walks over corners mispredict. */
static const uint8_t next_in_tri[3] = {1, 2, 0}, prev_in_tri[3] = {2, 0, 1};

typedef struct collapse_record {
    uint32_t removed, kept;
} collapse_record;

struct source_grid;

typedef struct lod {
    geo_lod_options opt;
    const geo_mesh *src;
    const geo_allocator *allocator; /* the source mesh's: every array below comes from it */
    size_t cap_v, cap_t;            /* the vertex and triangle counts the arrays were sized for */
    uint32_t nv, nt;
    float *pos;          /* 3 nv, updated by collapses */
    float *normals, *uvs, *colors; /* copies of the source attributes, or NULL */
    uint32_t *tri;       /* 3 nt; tri[3t] == NONE when dead */
    uint32_t *tri_face;  /* source face of each triangle, kept when the source has groups or materials */
    quadric *q;
    float *area_normal; /* 3 nv: area-weighted normals of the original faces each vertex stands for */
    uint32_t *first_corner, *next_corner;
    uint32_t *touched;   /* clock of the last change of each vertex */
    float *corner_cost;  /* cost of the edge leaving each corner (NaN: to be computed) */
    uint32_t *corner_refused; /* clock when that edge's collapse was refused (NONE: not) */
    uint32_t *ring_touched;   /* clock of the last change in each vertex's 1-ring */
    uint32_t *mark;      /* scratch tags for neighbourhood tests */
    uint8_t *locked, *border, *dead; /* locked: 0, LOD_LOCKED, LOD_SEAM or LOD_MATERIAL */
    /* Vertices sharing a position (NULL when none does): remap[v] is the
     * lowest index at v's position, wedge[] cycles through them. */
    uint32_t *remap, *wedge;
    bool any_seam; /* some vertex is LOD_SEAM */
    /* |Ss|² + |St|² (Sander et al. 2001) of the source's map were it
     * isometric up to scale: below it a face's stretch is no concern. 0
     * without uvs. */
    double uv_stretch_ref;
    uint32_t clock, tag;
    uint64_t live_tris;
    collapse_record *records; /* cap_v + 1 of them when a progressive mesh is built, else NULL */
    uint32_t record_count;
    double diag;
    double area; /* of the source's triangles */
    double longest_edge; /* how far a source triangle reaches from its first corner; set for queries without the grid */
    float box_lo[3], box_hi[3]; /* the source's bounding box */
    geo_lod_stats *stats;
    /* Big faces can fold over thin parts while every local test passes, so
     * results are also checked against the original surface nearest each
     * face's centroid, through a grid of the source built on first need. */
    struct source_grid *grid;
    size_t grid_bytes;
    uint32_t *grid_corner; /* the grid's corners when the source has polygons (3 per fan triangle) */
    size_t grid_corner_bytes;
    /* Attribute error in the quadric (Hoppe 1999): per vertex and attribute
     * channel j, the area-weighted sums G_j (3) and D_j of the faces' linear
     * fits s_j(p) = g_j.p + d_j, then one shared weight sum (attr_stride
     * doubles a vertex); their A, b, c terms are already in q. */
    uint32_t attr_channels, attr_stride;
    double *attr_q;
    float *attr_src[9];   /* channel j reads attr_src[j][v * attr_step[j]] */
    uint32_t attr_step[9];
    double attr_w[9];     /* the channel's weight, in squared diagonals */
    bool attr_normals;    /* normals are channels (renormalised after placing) */
    double worst;      /* largest collapse error so far */
} lod;

/* How a collapse is judged: passed to each attempt, never kept in the state. */
typedef struct collapse_rule {
    double max_error; /* absolute error a collapse may not exceed; 0: no limit */
    bool deep;        /* test the new faces against the source itself rather than the area normals */
} collapse_rule;

/* Texture stretch of triangle (q0, q1, q2) with uvs (t0, t1, t2): |Ss|² +
 * |St|², Ss and St the columns of the uv-to-surface Jacobian (Sander et al.
 * 2001; twice its L2 stretch squared). Infinite for a face with no uv area.
 * *uv_area2 gets twice its signed uv area. */
static inline double lod_uv_stretch2(const double q0[3], const float q1[3], const float q2[3], const float t0[2],
                                     const float t1[2], const float t2[2], double *uv_area2)
{
    double a2 = ((double)t1[0] - t0[0]) * ((double)t2[1] - t0[1]) - ((double)t2[0] - t0[0]) * ((double)t1[1] - t0[1]);
    *uv_area2 = a2;
    if (a2 == 0)
        return INFINITY;
    double ss = 0, st = 0;
    for (int k = 0; k < 3; k++) {
        double s_k = q0[k] * ((double)t1[1] - t2[1]) + q1[k] * ((double)t2[1] - t0[1]) + q2[k] * ((double)t0[1] - t1[1]);
        double t_k = q0[k] * ((double)t2[0] - t1[0]) + q1[k] * ((double)t0[0] - t2[0]) + q2[k] * ((double)t1[0] - t0[0]);
        ss += s_k * s_k;
        st += t_k * t_k;
    }
    return (ss + st) / (a2 * a2);
}

static inline bool tri_dead(const lod *s, uint32_t t)
{
    return s->tri[t * 3] == NONE;
}

/* The material of triangle t (GEO_NO_MATERIAL when the source has none). */
static inline uint32_t tri_material(const lod *s, uint32_t t)
{
    return s->src->face_materials ? s->src->face_materials[s->tri_face[t]] : GEO_NO_MATERIAL;
}

/* Whether directed edge a->b has no twin b->a in a live triangle (inline: the
 * loop asks it of every border edge of every pass). */
static inline bool geo_lod_is_boundary_edge(const lod *s, uint32_t a, uint32_t b)
{
    for (uint32_t c = s->first_corner[a]; c != NONE; c = s->next_corner[c]) {
        uint32_t t = c / 3;
        if (tri_dead(s, t))
            continue;
        /* a sits at corner c; the edge arriving at a comes from the previous corner. */
        uint32_t prev = s->tri[t * 3 + (c % 3 + 2) % 3];
        if (prev == b)
            return false;
    }
    return true;
}

static inline void prefetch(const void *p)
{
#if defined(__GNUC__)
    __builtin_prefetch(p);
#else
    (void)p;
#endif
}

/* ---- costs (quadric.c) -------------------------------------------------- */

/* The common case of edge_cost: both ends free, collapse mode, no
 * attribute channels, in registers without building the summed quadric; a
 * singular or far-off optimum takes the general path. (The full evaluation
 * rather than c + b.p at the optimum: that shortcut cancels worse, and the
 * order of near-equal costs matters to the result.) */
static inline bool edge_cost_free(const lod *s, uint32_t a, uint32_t b, double p[3], double *cost)
{
    const quadric *x = &s->q[a], *y = &s->q[b];
    double a00 = x->a00 + y->a00, a01 = x->a01 + y->a01, a02 = x->a02 + y->a02;
    double a11 = x->a11 + y->a11, a12 = x->a12 + y->a12, a22 = x->a22 + y->a22;
    double b0 = x->b0 + y->b0, b1 = x->b1 + y->b1, b2 = x->b2 + y->b2, c = x->c + y->c;
    double c00 = a11 * a22 - a12 * a12, c01 = a02 * a12 - a01 * a22, c02 = a01 * a12 - a02 * a11;
    double det = a00 * c00 + a01 * c01 + a02 * c02;
    double scale = a00 + a11 + a22;
    if (!(fabs(det) > LOD_SINGULAR_DETERMINANT * scale * scale * scale))
        return false;
    double c11 = a00 * a22 - a02 * a02, c12 = a01 * a02 - a00 * a12, c22 = a00 * a11 - a01 * a01;
    double inv = -1.0 / det;
    double p0 = inv * (c00 * b0 + c01 * b1 + c02 * b2);
    double p1 = inv * (c01 * b0 + c11 * b1 + c12 * b2);
    double p2 = inv * (c02 * b0 + c12 * b1 + c22 * b2);
    const float *pa = s->pos + (size_t)a * 3, *pb = s->pos + (size_t)b * 3;
    float d0 = pb[0] - pa[0], d1 = pb[1] - pa[1], d2 = pb[2] - pa[2];
    float o0 = (float)(2 * p0) - pa[0] - pb[0], o1 = (float)(2 * p1) - pa[1] - pb[1],
          o2 = (float)(2 * p2) - pa[2] - pb[2];
    if (!(o0 * o0 + o1 * o1 + o2 * o2 <= LOD_OPTIMUM_REACH2 * (d0 * d0 + d1 * d1 + d2 * d2)))
        return false; /* also NaN */
    p[0] = p0, p[1] = p1, p[2] = p2;
    double e = a00 * p0 * p0 + a11 * p1 * p1 + a22 * p2 * p2 + 2 * (a01 * p0 * p1 + a02 * p0 * p2 + a12 * p1 * p2) +
               2 * (b0 * p0 + b1 * p1 + b2 * p2) + c;
    *cost = e > 0 ? e : 0;
    return true;
}

/* For edge (a, b) with a seam vertex at an end: whether it runs along the
 * seam (open in index space, both ends on the seam or a seam vertex and a
 * locked one), with its twin edge (a2, b2) on the other side of the seam. */
bool geo_lod_seam_twin(const lod *s, uint32_t a, uint32_t b, uint32_t *a2, uint32_t *b2);

/* Whether a and b share live faces of two different materials: an edge of
 * a material boundary. */
bool geo_lod_is_material_edge(const lod *s, uint32_t a, uint32_t b);

/* edge_cost when edge_cost_free does not apply or gave up. */
double geo_lod_edge_cost_general(const lod *s, uint32_t a, uint32_t b, double p[3], uint32_t *keep);

/* Cost and placement of collapsing edge (a, b); *keep is the surviving
 * index. The common case stays inline: the general path's register saves
 * cost more than the free case's arithmetic. */
static inline double edge_cost(const lod *s, uint32_t a, uint32_t b, double p[3], uint32_t *keep)
{
    double fast;
    if (!s->locked[a] && !s->locked[b] && !s->attr_channels && s->opt.mode != GEO_LOD_HALFEDGE &&
        edge_cost_free(s, a, b, p, &fast)) {
        *keep = a;
        return fast;
    }
    return geo_lod_edge_cost_general(s, a, b, p, keep);
}

/* An edge's cost as geo_lod_run_until caches it per corner: a float, infinite for
 * edges that cannot or should not go. */
static inline float cached_cost(double c)
{
    return isfinite(c) && c < (double)FLT_MAX ? (float)c : INFINITY;
}

static inline void corner_ends(const lod *s, uint32_t corner, uint32_t *a, uint32_t *b)
{
    *a = s->tri[corner];
    *b = s->tri[corner - corner % 3 + next_in_tri[corner % 3]];
}

/* Costs the listed edges into s->corner_cost[corner[i]] (the four-wide
 * path where the CPU has AVX and edge_cost's fast case can apply). */
void geo_lod_cost_corners(lod *s, const uint32_t *corner, const uint32_t *a, const uint32_t *b, uint32_t n, bool avx);
/* Whether geo_lod_cost_corners may take its AVX path on this CPU. */
bool geo_lod_cpu_has_avx(void);
/* Adds face v of `area` to its vertices' attribute sums and quadrics. */
void geo_lod_attribute_add_face(lod *s, const uint32_t v[3], double area);
/* The new vertex's attributes: each channel's best value at p. */
void geo_lod_attribute_place(lod *s, uint32_t keep, uint32_t gone, const double p[3]);

/* ---- set-up and teardown (setup.c) -------------------------------------- */

/* The state for simplifying m (validated, fan-triangulated, quadrics,
 * boundaries and seams); free it with geo_lod_free even on failure. */
geo_status geo_lod_init(lod *s, const geo_mesh *m, const geo_lod_options *options, geo_lod_stats *stats);
void geo_lod_free(lod *s);

/* ---- collapses (loop.c) ------------------------------------------------- */

/* Tries a candidate; *done asks the caller to stop (error limit), *refused
 * says the collapse was invalid where it stands (topology or orientation). */
geo_status geo_lod_try_collapse(lod *s, candidate c, collapse_rule rule, bool *done, bool *refused);
/* Collapses until `target` triangles (or the error limit max_error, absolute), then repairs folds. */
geo_status geo_lod_run_until(lod *s, uint64_t target, double max_error, bool *exhausted);

/* ---- fold repair (repair.c) --------------------------------------------- */

geo_status geo_lod_repair_folds(lod *s, uint64_t target, double max_error);

/* ---- the nearest-surface search (source_grid.c) ------------------------- */

/* Builds the grid of the source's fan triangles; false when out of memory. */
bool geo_lod_grid_build(lod *s);
/* Whether the source is all triangles (its index array lists the fan triangles). */
bool geo_lod_triangle_source(const lod *s);
/* Sets s->longest_edge for queries without the grid; false when there is nothing to go by. */
bool geo_lod_measure_longest_edge(lod *s);
/* Whether a face with normal n and centroid c faces the way of the source nearest c. */
bool geo_lod_agrees_with_source_near(const lod *s, const float n[3], const float c[3], const uint32_t hint[3]);
/* The same for the face (p, pu, pw) with normal n. */
bool geo_lod_agrees_with_source_at(const lod *s, const double n[3], const double p[3], const float *pu,
                                   const float *pw, const uint32_t hint[3]);

/* ---- progressive meshes (progressive.c) ---------------------------------- */

/* The bytes of a progressive mesh's per-vertex or per-face array for n of them. */
size_t geo_lod_pm_array_bytes(uint32_t n);
/* A progressive mesh of `mesh` (whose allocator it takes) and its arrays,
 * sized by geo_lod_pm_array_bytes for the mesh's vertex and face counts; on
 * failure all three are freed. */
geo_status geo_lod_pm_assemble(geo_mesh *mesh, uint32_t *collapse_to, uint32_t *face_level, uint32_t base_vertices,
                               geo_progressive_mesh **out);

#endif
