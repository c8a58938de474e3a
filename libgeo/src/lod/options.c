/* The option rules shared by geo_lod_simplify and its peers (lod_options.h). */
#define _POSIX_C_SOURCE 200809L
#include <string.h>

#include "internal/error.h"
#include "lod/lod_options.h"

geo_lod_options geo_lod_options_default(void)
{
    geo_lod_options o;
    memset(&o, 0, sizeof o);
    return o;
}

static const char *const mode_names[] = {[GEO_LOD_COLLAPSE] = "collapse", [GEO_LOD_HALFEDGE] = "halfedge"};

const char *geo_lod_mode_name(geo_lod_mode mode)
{
    return geo_enum_name(mode_names, GEO_COUNT_OF(mode_names), (int)mode);
}

geo_status geo_lod_mode_from_name(const char *name, geo_lod_mode *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(mode_names, GEO_COUNT_OF(mode_names), "mode", name, &value);
    if (!s)
        *out = (geo_lod_mode)value;
    return s;
}

geo_status geo_lod_options_resolve(const geo_lod_options *options, uint64_t triangles, bool default_ratio,
                                   geo_lod_options *out, uint64_t *target)
{
    geo_lod_options o = options ? *options : geo_lod_options_default();
    if (!isfinite(o.target_ratio) || o.target_ratio < 0 || o.target_ratio > 1)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "simplify: the ratio must be in [0, 1]");
    if (!isfinite(o.max_error) || o.max_error < 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "simplify: the error must be finite and non-negative");
    if (default_ratio && o.target_ratio == 0 && o.target_triangles == 0 && o.max_error == 0)
        o.target_ratio = GEO_LOD_DEFAULT_RATIO;
    *out = o;
    if (target)
        *target = geo_lod_target_count(o.target_triangles, o.target_ratio, triangles);
    return GEO_OK;
}
