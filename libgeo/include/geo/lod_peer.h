/* Peer simplifiers behind the LOD interface, for cross-checking libgeo's
 * quadric edge collapse (geo/lod.h) against established implementations:
 *
 *   GEO_LOD_BACKEND_OPENMESH  OpenMesh's Decimater with ModQuadric (area-
 *                             weighted Garland–Heckbert quadrics, priority)
 *                             and ModNormalFlipping (rejects collapses that
 *                             turn a face normal by more than 90°). It is a
 *                             halfedge collapse: survivors keep their
 *                             positions (geo/lod.h's GEO_LOD_HALFEDGE).
 *   GEO_LOD_BACKEND_CGAL      CGAL's Surface_mesh_simplification::edge_collapse
 *                             with the Garland–Heckbert plane policies
 *                             (unweighted plane quadrics, optimal placement,
 *                             GEO_LOD_COLLAPSE's counterpart).
 *
 * Both work in shim files (shim/openmesh_lod.cpp, shim/cgal_uv.cpp) and
 * report GEO_ERR_UNSUPPORTED when libgeo is built without the library.
 */
#ifndef GEO_LOD_PEER_H
#define GEO_LOD_PEER_H

#include <stdbool.h>

#include "geo/core.h"
#include "geo/lod.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum geo_lod_backend {
    GEO_LOD_BACKEND_GEO = 0, /* geo_lod_simplify itself */
    GEO_LOD_BACKEND_OPENMESH = 1,
    GEO_LOD_BACKEND_CGAL = 2
} geo_lod_backend;

/* True when the backend is built in (GEO_LOD_BACKEND_GEO always is). */
bool geo_lod_backend_available(geo_lod_backend backend);
/* "geo", "openmesh", "cgal". */
const char *geo_lod_backend_name(geo_lod_backend backend);
/* The inverse of geo_lod_backend_name; GEO_ERR_INVALID_ARGUMENT, with a
 * message listing the valid names, for other names. */
geo_status geo_lod_backend_from_name(const char *name, geo_lod_backend *out);

/* Simplifies `mesh` in place with `backend`; GEO_LOD_BACKEND_GEO is
 * geo_lod_simplify.
 *
 * The peers honour target_triangles, target_ratio and max_error with the
 * same meaning (the first reached stops; none means a ratio of 0.5) and
 * lock_border; mode, border_weight and keep_seams_free are theirs to decide
 * (see above). They need an oriented manifold: other input gives
 * GEO_ERR_INVALID_DATA naming what is wrong (geo_lod_simplify handles it).
 * Polygons are fan-triangulated, triangles with a repeated corner dropped.
 * The result keeps positions only: normals, uvs, colours, groups, materials,
 * lines and points are dropped, unreferenced vertices removed. A target not
 * below the input's triangle count, or an input without triangles, leaves
 * the mesh as it is. Vertices split along texture seams are unconnected to
 * the peers, so a seam is a border to them (lock_border keeps it closed).
 *
 * stats->error for a peer is the largest, over the collapses it made, RMS
 * distance of the new vertex to the face planes gathered in its quadric:
 * sqrt(cost / weight), the weight being the summed face area for OpenMesh
 * (its quadrics are area-weighted, as libgeo's) and the plane count for CGAL
 * (unweighted; its border planes, scaled by 100, are not counted, so the
 * figure is large next to borders). The same figure bounds max_error; CGAL
 * re-costs every edge at a changed vertex, so its bound holds exactly, while
 * OpenMesh checks it when a collapse is queued and re-queues only the ring
 * of the removed vertex, so a collapse whose target's quadric grew since may
 * overshoot it slightly (the error reported is the one actually reached).
 * locked_vertices counts the boundary vertices lock_border froze;
 * rejected_flip and rejected_topology are not counted (0). */
geo_status geo_lod_peer_simplify(geo_mesh *mesh, geo_lod_backend backend, const geo_lod_options *options,
                                 geo_lod_stats *stats);

#ifdef __cplusplus
}
#endif

#endif /* GEO_LOD_PEER_H */
