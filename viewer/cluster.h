/* A moving-camera preview by vertex clustering (Rossignac & Borrel): the
 * vertices are snapped to a uniform grid and each occupied cell becomes one
 * vertex, so a million triangles reduce in a fraction of a second, long
 * before the quadric simplification of the same mesh is ready. */
#ifndef GEO_VIEW_CLUSTER_H
#define GEO_VIEW_CLUSTER_H

#include <geo/mesh.h>

#include <stdint.h>

/* About `target_triangles` triangles (within a few tens of percent) made from
 * the faces of `mesh`: each cell's vertex is the mean of the vertices it
 * holds (and of their colours), triangles whose corners share a cell are
 * dropped, and normals are left to the renderer, which averages the faces'.
 * Lines, points, UVs and materials are not kept. */
geo_status geo_view_cluster(const geo_mesh *mesh, uint64_t target_triangles, geo_mesh **out);

#endif
