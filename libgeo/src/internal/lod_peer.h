/* The contract between lod_peer.c and the peer simplifiers in the shim
 * (shim/openmesh_lod.cpp, shim/cgal_uv.cpp). lod_peer.c validates the input
 * first, so the shim receives an oriented manifold triangle list with
 * in-range indices, finite positions and no repeated corner. */
#ifndef GEO_INTERNAL_LOD_PEER_H
#define GEO_INTERNAL_LOD_PEER_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct geo_lod_peer_job {
    uint32_t vertex_count;
    const float *positions; /* 3 * vertex_count */
    uint32_t triangle_count;
    const uint32_t *triangles; /* 3 * triangle_count */
    uint64_t target_triangles; /* stop at this many triangles; 0: no count target */
    double max_error;          /* absolute RMS plane distance a collapse may reach; 0: no limit */
    bool lock_border;

    /* Results, arrays from malloc (freed by the caller). */
    uint32_t out_vertex_count;
    float *out_positions;
    uint32_t out_triangle_count;
    uint32_t *out_triangles;
    uint32_t collapses;
    uint32_t locked_vertices;
    double error; /* largest RMS plane distance of a collapse made (see geo/lod_peer.h) */
} geo_lod_peer_job;

geo_status geo_openmesh_lod_run(geo_lod_peer_job *job);
geo_status geo_cgal_lod_run(geo_lod_peer_job *job);

#ifdef __cplusplus
}
#endif

#endif
