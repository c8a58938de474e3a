/* Stands in for shim/cgal_uv.cpp in builds without CGAL's Eigen-based
 * packages (GEO_WITH_CGAL=OFF, or libcgal-dev / libeigen3-dev missing), so
 * that geo/cgal_uv.h links in every build. The CGAL peer simplifier of the
 * same shim has its stand-in in lod_peer.c. */
#include "geo/cgal_uv.h"
#include "internal/error.h"

geo_status geo_cgal_uv_lscm(geo_mesh *mesh)
{
    (void)mesh;
    return geo_fail(GEO_ERR_UNSUPPORTED,
                    "uv: LSCM with CGAL needs a build with GEO_WITH_CGAL=ON (libcgal-dev, libeigen3-dev)");
}
