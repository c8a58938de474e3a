/* The per-format readers and writers behind geo_mesh_read / geo_mesh_write.
 * Readers parse from a stream into an empty mesh; `name` is the path used in
 * messages. Writers write to an open stream; `path` is the target's final
 * path (OBJ writes its .mtl beside it), NULL for stdout. */
#ifndef GEO_INTERNAL_FORMATS_H
#define GEO_INTERNAL_FORMATS_H

#include <stdio.h>

#include "geo/io.h"

#define GEO_FORMAT_FUNCTIONS(fmt)                                                                  \
    geo_status geo_##fmt##_read_stream(FILE *in, const char *name, const geo_read_options *options, \
                                       geo_mesh *mesh, geo_read_stats *stats);                    \
    geo_status geo_##fmt##_write_stream(FILE *out, const char *path, const geo_mesh *mesh,         \
                                        const geo_write_options *options);

GEO_FORMAT_FUNCTIONS(obj)
GEO_FORMAT_FUNCTIONS(off)
GEO_FORMAT_FUNCTIONS(ply)
GEO_FORMAT_FUNCTIONS(stl)

#undef GEO_FORMAT_FUNCTIONS

#endif
