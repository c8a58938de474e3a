/* CGAL-backed surface parameterization (CGAL's Surface_mesh_parameterization).
 * Works when libgeo is built with GEO_WITH_CGAL and CGAL's Eigen support;
 * other builds link it too and report GEO_ERR_UNSUPPORTED. */
#ifndef GEO_CGAL_UV_H
#define GEO_CGAL_UV_H

#include "geo/core.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Least-squares conformal map (Lévy et al. 2002) of a disk-like triangle or
 * polygon mesh (one boundary loop, Euler characteristic 1), pinned at two
 * far boundary vertices, normalised to fit [0, 1]² with its aspect kept.
 * Writes mesh->uvs. Other topologies give GEO_ERR_INVALID_DATA. */
geo_status geo_cgal_uv_lscm(geo_mesh *mesh);

#ifdef __cplusplus
}
#endif

#endif
