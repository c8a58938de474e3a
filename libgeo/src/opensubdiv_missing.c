/* Stands in for shim/opensubdiv.cpp in builds without OpenSubdiv
 * (GEO_WITH_OPENSUBDIV=OFF or libosd-dev missing), so that geo/opensubdiv.h
 * links in every build; geo_mesh_subdivide then uses its C implementation. */
#include <string.h>

#include "geo/opensubdiv.h"
#include "internal/error.h"

bool geo_opensubdiv_available(void) { return false; }

geo_status geo_opensubdiv_refine(int scheme, uint32_t level, bool limit, uint32_t vertex_count, const float *positions,
                                 uint32_t face_count, const uint32_t *face_offsets, const uint32_t *indices,
                                 const float *corner_uvs, geo_subdivision_result *out)
{
    (void)scheme; (void)level; (void)limit; (void)vertex_count; (void)positions; (void)face_count;
    (void)face_offsets; (void)indices; (void)corner_uvs;
    memset(out, 0, sizeof *out);
    return geo_fail(GEO_ERR_UNSUPPORTED, "subdivide: libgeo was built without OpenSubdiv (GEO_WITH_OPENSUBDIV=OFF)");
}
