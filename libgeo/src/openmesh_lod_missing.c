/* Stands in for shim/openmesh_lod.cpp in builds without OpenMesh
 * (GEO_WITH_OPENMESH=OFF, or libopenmesh-dev missing), so that the OpenMesh
 * peer of geo/lod_peer.h answers in every build. */
#include "internal/error.h"
#include "internal/lod_peer.h"

geo_status geo_openmesh_lod_run(geo_lod_peer_job *job)
{
    (void)job;
    return geo_fail(GEO_ERR_UNSUPPORTED,
                    "simplify: the OpenMesh peer needs a build with GEO_WITH_OPENMESH=ON (libopenmesh-dev)");
}
