/* The Draco pieces behind geo_mesh_read / geo_mesh_write for .drc files. */
#ifndef GEO_INTERNAL_DRACO_IO_H
#define GEO_INTERNAL_DRACO_IO_H

#include <stdio.h>

#include "geo/draco.h"
#include "geo/io.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Decodes into an empty mesh (the shim); memory_limit 0 means the default. */
geo_status geo_draco_decode_into(const void *data, size_t size, const char *name, uint64_t memory_limit,
                                 geo_mesh *mesh);

/* Reads the whole stream (bounded by options->memory_limit) and decodes it. */
geo_status geo_drc_read_stream(FILE *in, const char *name, const geo_read_options *options, geo_mesh *mesh,
                               geo_read_stats *stats);
/* Encodes with the default settings; attributes follow the write options. */
geo_status geo_drc_write_stream(FILE *out, const char *path, const geo_mesh *mesh,
                                const geo_write_options *options);

#ifdef __cplusplus
}
#endif

#endif
