/* Draco: options, atomic writing and the .drc stream reader/writer. The
 * coding itself is in shim/draco.cpp; without it draco_missing.c stands in
 * and every call reports GEO_ERR_UNSUPPORTED. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "geo/draco.h"
#include "internal/alloc.h"
#include "internal/draco_io.h"
#include "internal/error.h"
#include "internal/format_io.h"
#include "internal/output.h"

geo_draco_options geo_draco_options_default(void)
{
    geo_draco_options o;
    memset(&o, 0, sizeof o);
    o.position_bits = 11;
    o.uv_bits = 10;
    o.normal_bits = 8;
    o.compression_level = 7;
    return o;
}

static geo_status write_encoded(FILE *out, const char *name, const void *data, size_t size)
{
    if (fwrite(data, 1, size, out) != size)
        return geo_fail(GEO_ERR_IO, "%s: write failed: %s", name, strerror(errno));
    return GEO_OK;
}

geo_status geo_draco_write(const char *path, const geo_mesh *mesh, const geo_draco_options *options,
                           geo_draco_stats *stats)
{
    void *data;
    size_t size;
    geo_status s = geo_draco_encode(mesh, options, &data, &size, stats);
    if (s)
        return s;
    geo_output out;
    s = geo_output_open_hooked(&out, path, mesh->allocator, options ? options->temp_file_hook : NULL,
                               options ? options->temp_file_user : NULL);
    if (s) {
        geo_draco_free(data);
        return s;
    }
    s = write_encoded(out.file, path, data, size);
    geo_draco_free(data);
    if (s) {
        geo_output_abort(&out);
        return s;
    }
    return geo_output_commit(&out);
}

geo_status geo_drc_read_stream(FILE *in, const char *name, const geo_read_options *options, geo_mesh *mesh,
                               geo_read_stats *stats)
{
    uint64_t limit = options && options->memory_limit ? options->memory_limit : (uint64_t)16 << 30;
    const geo_allocator *a = mesh->allocator;
    unsigned char *data;
    size_t size, capacity;
    geo_status s = geo_read_whole_stream(in, name, a, limit, &data, &size, &capacity);
    if (s)
        return s;
    if (stats)
        stats->bytes = size;
    s = geo_draco_decode_into(data, size, name, limit, mesh);
    geo_free(a, data, capacity);
    return s;
}

geo_status geo_drc_write_stream(FILE *out, const char *path, const geo_mesh *mesh,
                                const geo_write_options *options)
{
    geo_draco_options o = geo_draco_options_default();
    o.no_normals = options->no_normals;
    o.no_uvs = options->no_uvs;
    void *data;
    size_t size;
    geo_status s = geo_draco_encode(mesh, &o, &data, &size, NULL);
    if (s)
        return s;
    s = write_encoded(out, path ? path : "<stdout>", data, size);
    geo_draco_free(data);
    return s;
}
