/* Draco mesh compression (Google's libdraco, through a C++ shim).
 *
 * Positions, normals and UVs are quantised to a chosen number of bits and
 * the connectivity is coded with Edgebreaker; the bound on the position error
 * is (bounding box extent) / 2^position_bits per coordinate. Draco stores
 * triangles only: polygon faces are fan-triangulated on encode, polylines,
 * points, colours, groups and materials are not kept.
 *
 * Built only with GEO_WITH_DRACO; otherwise every call returns
 * GEO_ERR_UNSUPPORTED. Decoding never trusts the data: truncated or corrupt
 * input fails with GEO_ERR_INVALID_DATA.
 */
#ifndef GEO_DRACO_H
#define GEO_DRACO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/io.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* compression_level value for draco's level 0 (fastest, sequential coding),
 * since 0 in a zeroed options struct means the default. */
#define GEO_DRACO_LEVEL_FASTEST (-1)

typedef struct geo_draco_options {
    int position_bits;     /* quantisation bits for positions, 1..30; 0: 11 (draco_encoder -qp) */
    int uv_bits;           /* texture coordinates, 1..30; 0: 10 (-qt) */
    int normal_bits;       /* normals, 1..30; 0: 8 (-qn) */
    int compression_level; /* 1..10, higher is smaller and slower; 0: 7 (-cl); GEO_DRACO_LEVEL_FASTEST: 0 */
    bool no_normals, no_uvs; /* leave out attributes the mesh has */
    geo_temp_file_hook temp_file_hook; /* geo_draco_write: as in geo_write_options; may be NULL */
    void *temp_file_user;
} geo_draco_options;
geo_draco_options geo_draco_options_default(void);

typedef struct geo_draco_stats {
    size_t bytes;           /* encoded size */
    uint32_t vertices;      /* vertices encoded */
    uint32_t triangles;     /* triangles encoded (after fan triangulation) */
    double bits_per_vertex; /* 8 * bytes / vertices */
} geo_draco_stats;

/* True when this build has Draco. */
bool geo_draco_available(void);

/* Encodes `mesh` into a newly allocated buffer (*data, *size), freed with
 * geo_draco_free. `options` and `stats` may be NULL. */
geo_status geo_draco_encode(const geo_mesh *mesh, const geo_draco_options *options, void **data, size_t *size,
                            geo_draco_stats *stats);
void geo_draco_free(void *data);

/* Decodes a Draco triangle mesh from memory; `name` (may be NULL) prefixes
 * error messages. `options` (may be NULL) gives the allocator and the memory
 * limit: the face and vertex counts a file declares are checked against it
 * before libdraco allocates for them. */
geo_status geo_draco_decode(const void *data, size_t size, const char *name, const geo_read_options *options,
                            geo_mesh **out);

/* Encodes and writes atomically to `path` ("-" for stdout). */
geo_status geo_draco_write(const char *path, const geo_mesh *mesh, const geo_draco_options *options,
                           geo_draco_stats *stats);

#ifdef __cplusplus
}
#endif

#endif /* GEO_DRACO_H */
