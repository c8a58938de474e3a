/* What the patch modules share and nobody else sees: the direct evaluation
 * (§8.12), the grid kernels (§8.14) and the edge topology that makes the
 * tessellation watertight. The public entry points are in geo/patch.h. */
#ifndef GEO_INTERNAL_PATCH_H
#define GEO_INTERNAL_PATCH_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/patch.h"

/* ---- direct evaluation (patch_eval.c) ---------------------------------------------- */

/* Position and the two partial derivatives by the double Bernstein sum;
 * du and dv may be NULL. */
void geo_patch_eval_direct(const double *cp, double u, double v, double p[3], double du[3], double dv[3]);
/* Squared diagonal of the control net's bounding box: the scale the
 * degenerate-normal test is relative to. */
double geo_patch_scale2(const double *cp);
/* Unit normal from the partial derivatives, or from a point a short way
 * inside the patch where they vanish; true when it took that fallback. */
bool geo_patch_unit_normal(const double *cp, double u, double v, const double du[3], const double dv[3],
                           double scale2, double n[3]);
/* The (nu+1) x (nv+1) grid of one patch by a direct method per point
 * (Horner, de Casteljau or the Bernstein sum), row k contiguous. */
void geo_patch_grid_direct(const double *cp, uint32_t nu, uint32_t nv, geo_eval_method method, float *pos);

/* ---- the grid by row-wise forward differencing (patch_grid.c) ------------------------ */

/* The weights at t/n for t = 0..n, computed once per grid call and shared
 * by all its patches, each also splatted (w_a in all four lanes: the
 * kernels multiply by it from memory and keep their registers for the
 * state), and the border weights splatted likewise; past the table's size
 * (where rows are long and the weights' cost vanishes beside them) they are
 * computed per use. */
#define FD_WEIGHT_TABLE 257
typedef struct weight_table {
    uint32_t n;
    bool filled;
    float w[FD_WEIGHT_TABLE][4];
    _Alignas(16) float splat[FD_WEIGHT_TABLE][16];
    _Alignas(16) float border[FD_WEIGHT_TABLE][16];
} weight_table;

/* Both directions' tables of one grid call: nu x nv steps. */
typedef struct fd_plan {
    weight_table wu, wv_own;
    const weight_table *wv;
    bool avx; /* grid_small's kernel can run */
} fd_plan;

void geo_fd_plan_init(fd_plan *plan, uint32_t nu, uint32_t nv);
/* The grid of one patch, row k (v = k/nv) contiguous: pos[(k * (nu+1) + i) * 3],
 * its border bit-identical to any neighbour's; du and dv (both or neither)
 * receive the partial derivatives. */
void geo_patch_grid_fd(const fd_plan *plan, const double *cp, float *pos, float *du, float *dv);
/* Overwrites the grid's border with the exact, orientation-independent
 * edge points (for grids computed by a direct method). */
void geo_patch_grid_edges(const double *cp, uint32_t nu, uint32_t nv, float *pos);

/* ---- edge topology (patch_edges.c) --------------------------------------------------- */

#define NO_VERTEX UINT32_MAX

/* Which vertex each patch's corners and border edges use: border vertices
 * are numbered 0..border_vertices-1 in the order patches first reach them,
 * then each patch's (nu-1) x (nv-1) interior block in patch order. */
typedef struct edge_welder {
    uint32_t border_vertices, vertex_count;
    uint32_t *corner;         /* 4 per patch: grid corners (0,0), (nu,0), (0,nv), (nu,nv) */
    uint32_t *edge_first;     /* 4 per patch: the vertex of the edge's canonical point 1; NO_VERTEX if collapsed */
    uint8_t *edge_flags;      /* 4 per patch */
    uint32_t *interior_first; /* per patch */
    const geo_allocator *allocator;
    uint32_t patch_count;
} edge_welder;

/* steps: (nu, nv) per patch. */
geo_status geo_edge_welder_init(edge_welder *w, const geo_patch_set *set, const uint32_t *steps);
void geo_edge_welder_free(edge_welder *w);
/* The vertices along edge e of patch p, ids[0..n] in the patch's own
 * direction (n steps), corners included; a collapsed edge is its corner. */
void geo_edge_welder_ids(const edge_welder *w, uint32_t p, uint32_t e, uint32_t n, uint32_t *ids);

/* Step counts (nu, nv) per patch from a flatness tolerance, equal across
 * shared edges, each at most cap. */
geo_status geo_patch_plan_adaptive(const geo_patch_set *set, double tol, uint32_t cap, uint32_t *steps);

#endif
