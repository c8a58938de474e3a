/* placeholder until the off reader/writer lands */
#include "internal/error.h"
#include "internal/formats.h"

geo_status geo_off_read_stream(FILE *in, const char *name, const geo_read_options *options, geo_mesh *mesh,
                               geo_read_stats *stats)
{
    (void)in; (void)options; (void)mesh; (void)stats;
    return geo_fail(GEO_ERR_UNSUPPORTED, "%s: off reading not implemented", name);
}

geo_status geo_off_write_stream(FILE *out, const char *path, const geo_mesh *mesh, const geo_write_options *options)
{
    (void)out; (void)mesh; (void)options;
    return geo_fail(GEO_ERR_UNSUPPORTED, "%s: off writing not implemented", path ? path : "-");
}
