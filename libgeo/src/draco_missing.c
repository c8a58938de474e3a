/* Stands in for shim/draco.cpp in builds without Draco (GEO_WITH_DRACO=OFF
 * or libdraco-dev missing), so that geo/draco.h links in every build: every
 * coding call reports GEO_ERR_UNSUPPORTED. */
#include <stdlib.h>

#include "geo/draco.h"
#include "internal/draco_io.h"
#include "internal/error.h"

static geo_status not_built(void)
{
    return geo_fail(GEO_ERR_UNSUPPORTED, "draco: Draco support is not built in (GEO_WITH_DRACO=OFF)");
}

bool geo_draco_available(void)
{
    return false;
}

geo_status geo_draco_encode(const geo_mesh *mesh, const geo_draco_options *options, void **data, size_t *size,
                            geo_draco_stats *stats)
{
    (void)mesh, (void)options, (void)stats;
    *data = NULL;
    *size = 0;
    return not_built();
}

void geo_draco_free(void *data)
{
    free(data);
}

geo_status geo_draco_decode_into(const void *data, size_t size, const char *name, uint64_t memory_limit,
                                 geo_mesh *mesh)
{
    (void)data, (void)size, (void)name, (void)memory_limit, (void)mesh;
    return not_built();
}

geo_status geo_draco_decode(const void *data, size_t size, const char *name, const geo_read_options *options,
                            geo_mesh **out)
{
    (void)data, (void)size, (void)name, (void)options;
    *out = NULL;
    return not_built();
}
