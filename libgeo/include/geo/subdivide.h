/* Subdivision surfaces (book §8.15: "subdividing ... to create models with
 * higher resolution"): uniform Catmull-Clark and Loop refinement, with UVs
 * carried as face-varying data, and projection to the limit surface.
 *
 * Two implementations behind one call: OpenSubdiv's Far (when built with
 * GEO_WITH_OPENSUBDIV) and a compact C one that needs nothing. Both use the
 * same rules: boundaries are smooth B-spline curves, pinned at corners (a
 * boundary vertex of a single face; OpenSubdiv's VTX_BOUNDARY_EDGE_AND_CORNER),
 * UVs are interpolated linearly per face (FVAR_LINEAR_ALL), so the two agree
 * to rounding on refined positions.
 */
#ifndef GEO_SUBDIVIDE_H
#define GEO_SUBDIVIDE_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum geo_subdivision_scheme {
    GEO_SUBDIVISION_CATMULL_CLARK = 0, /* any polygons -> quads */
    GEO_SUBDIVISION_LOOP               /* triangles -> triangles (polygons are fan-triangulated first) */
} geo_subdivision_scheme;

typedef enum geo_subdivision_backend {
    GEO_SUBDIVISION_AUTO = 0,   /* OpenSubdiv when built in, else the C implementation */
    GEO_SUBDIVISION_BUILTIN,    /* the C implementation */
    GEO_SUBDIVISION_OPENSUBDIV  /* GEO_ERR_UNSUPPORTED when not built in */
} geo_subdivision_backend;

/* "catmark" (also read as "catmull-clark"), "loop"; and "auto", "builtin",
 * "opensubdiv". from_name returns GEO_ERR_INVALID_ARGUMENT for any other
 * name (*out unchanged; the message lists the valid names). */
const char *geo_subdivision_scheme_name(geo_subdivision_scheme scheme);
geo_status geo_subdivision_scheme_from_name(const char *name, geo_subdivision_scheme *out);
const char *geo_subdivision_backend_name(geo_subdivision_backend backend);
geo_status geo_subdivision_backend_from_name(const char *name, geo_subdivision_backend *out);

typedef struct geo_subdivide_options {
    geo_subdivision_scheme scheme;
    uint32_t level;     /* uniform refinement levels, >= 1 */
    /* Move the final vertices onto the limit surface. Normals then come from
     * the limit tangents (OpenSubdiv) or from the limit mesh's faces (C). */
    bool limit;
    geo_subdivision_backend backend;
    uint64_t max_faces; /* refuse larger outputs before allocating; 0: 2^26 */
    /* Bytes of the output mesh and working memory, estimated from the level
     * and the input's counts before anything is allocated; over it
     * GEO_ERR_LIMIT with the estimate in the message. 0:
     * GEO_MEMORY_LIMIT_DEFAULT (1 GiB). */
    uint64_t memory_limit;
} geo_subdivide_options;
geo_subdivide_options geo_subdivide_options_default(void);

typedef struct geo_subdivide_stats {
    uint32_t vertices, faces;
    uint64_t estimated_faces;   /* the pre-check: faces after `level` refinements */
    const char *backend;        /* "builtin" or "opensubdiv" */
    double seconds;             /* CPU time of the refinement */
} geo_subdivide_stats;

/* Faces after `level` uniform refinements of `mesh` (no allocation). */
uint64_t geo_subdivide_estimate(const geo_mesh *mesh, geo_subdivision_scheme scheme, uint32_t level);

/* Refines `mesh` into a new mesh. Topology comes from the mesh's positions
 * (vertex_origin when present, so UV seams do not tear the surface). */
geo_status geo_mesh_subdivide(const geo_mesh *mesh, const geo_subdivide_options *options, geo_mesh **out,
                              geo_subdivide_stats *stats);

#ifdef __cplusplus
}
#endif

#endif /* GEO_SUBDIVIDE_H */
