/* The OpenSubdiv shim (libgeo/shim/opensubdiv.cpp): uniform refinement with
 * Far::TopologyRefiner and Far::PrimvarRefiner behind a C interface. Most
 * callers want geo_mesh_subdivide (geo/subdivide.h), which uses this when it
 * is built in; the raw form exists for the comparison benchmark. */
#ifndef GEO_OPENSUBDIV_H
#define GEO_OPENSUBDIV_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A refined polygon soup over shared vertices, arrays from malloc. */
typedef struct geo_subdivision_result {
    uint32_t vertex_count;
    float *positions;     /* 3 * vertex_count */
    float *normals;       /* 3 * vertex_count when limit normals were computed, else NULL */
    uint32_t face_count;
    uint32_t *face_offsets; /* face_count + 1 */
    uint32_t *indices;      /* face_offsets[face_count] */
    float *corner_uvs;      /* 2 per corner (face-varying), or NULL */
} geo_subdivision_result;
void geo_subdivision_result_free(geo_subdivision_result *result);

/* True when libgeo was built with the OpenSubdiv shim. */
bool geo_opensubdiv_available(void);

/* scheme: 0 Catmull-Clark, 1 Loop (triangles only). Faces index `positions`
 * (CSR); corner_uvs (2 per corner) may be NULL. GEO_ERR_UNSUPPORTED when not built in. */
geo_status geo_opensubdiv_refine(int scheme, uint32_t level, bool limit, uint32_t vertex_count, const float *positions,
                                 uint32_t face_count, const uint32_t *face_offsets, const uint32_t *indices,
                                 const float *corner_uvs, geo_subdivision_result *out);

#ifdef __cplusplus
}
#endif

#endif /* GEO_OPENSUBDIV_H */
