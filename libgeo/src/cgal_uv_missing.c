/* Stands in for shim/cgal_uv.cpp in builds without CGAL's Eigen-based
 * packages (GEO_WITH_CGAL=OFF, or libcgal-dev / libeigen3-dev missing), so
 * that geo/cgal_uv.h and the CGAL peer simplifier of the same shim link in
 * every build. */
#include "geo/cgal_uv.h"
#include "internal/error.h"
#include "internal/lod_peer.h"

geo_status geo_cgal_uv_lscm(geo_mesh *mesh)
{
    (void)mesh;
    return geo_fail(GEO_ERR_UNSUPPORTED,
                    "uv: LSCM with CGAL needs a build with GEO_WITH_CGAL=ON (libcgal-dev, libeigen3-dev)");
}

geo_status geo_cgal_lod_run(geo_lod_peer_job *job)
{
    (void)job;
    return geo_fail(GEO_ERR_UNSUPPORTED,
                    "simplify: the CGAL peer needs a build with GEO_WITH_CGAL=ON (libcgal-dev, libeigen3-dev)");
}
