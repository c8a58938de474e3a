/* EXT_meshopt_compression's encoding side: one buffer view's bytes through
 * libmeshoptimizer's vertex codec (ATTRIBUTES) or index codecs (TRIANGLES,
 * INDICES), the formats the extension names (vertex codec version 0, index
 * codec version 1, the library's defaults). Without libmeshoptimizer the
 * encoder is not there and the write fails with GEO_ERR_UNSUPPORTED. */
#include <string.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/gltf_io.h"

#ifdef GEO_HAVE_MESHOPT
#include <meshoptimizer.h>
#endif

geo_status geo_gltf_meshopt_encode(const geo_allocator *a, geo_gltf_meshopt_mode mode, const void *data, size_t count,
                                   size_t stride, unsigned char **out, size_t *size, size_t *capacity)
{
    *out = NULL;
    *size = *capacity = 0;
#ifdef GEO_HAVE_MESHOPT
    size_t vertices = 0;
    if (mode != GEO_GLTF_MESHOPT_ATTRIBUTES) {
        /* the index codecs' bounds want the vertex count: one past the largest index */
        const uint32_t *idx = data;
        for (size_t i = 0; i < count; i++)
            vertices = idx[i] >= vertices ? (size_t)idx[i] + 1 : vertices;
        if (stride != 4 || (mode == GEO_GLTF_MESHOPT_TRIANGLES && count % 3))
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "meshopt: %zu indices of %zu bytes cannot be coded as %s", count,
                            stride, mode == GEO_GLTF_MESHOPT_TRIANGLES ? "triangles" : "indices");
    } else if (stride % 4 || stride > 256) {
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "meshopt: a vertex of %zu bytes cannot be coded", stride);
    }
    size_t bound = mode == GEO_GLTF_MESHOPT_ATTRIBUTES ? meshopt_encodeVertexBufferBound(count, stride)
                   : mode == GEO_GLTF_MESHOPT_TRIANGLES ? meshopt_encodeIndexBufferBound(count, vertices)
                                                        : meshopt_encodeIndexSequenceBound(count, vertices);
    unsigned char *buf = geo_alloc(a, bound ? bound : 1);
    if (!buf)
        return geo_fail_oom();
    size_t n = mode == GEO_GLTF_MESHOPT_ATTRIBUTES ? meshopt_encodeVertexBuffer(buf, bound, data, count, stride)
               : mode == GEO_GLTF_MESHOPT_TRIANGLES ? meshopt_encodeIndexBuffer(buf, bound, data, count)
                                                    : meshopt_encodeIndexSequence(buf, bound, data, count);
    if (!n) { /* 0 only when the buffer is smaller than the bound said */
        geo_free(a, buf, bound ? bound : 1);
        return geo_fail(GEO_ERR_INVALID_DATA, "meshopt: encoding %zu elements of %zu bytes failed", count, stride);
    }
    *out = buf;
    *size = n;
    *capacity = bound ? bound : 1;
    return GEO_OK;
#else
    (void)a, (void)mode, (void)data, (void)count, (void)stride;
    return geo_fail(GEO_ERR_UNSUPPORTED, "EXT_meshopt_compression: this build has no libmeshoptimizer "
                                         "(install libmeshoptimizer-dev and rebuild)");
#endif
}

geo_status geo_gltf_meshopt_filter_oct(const geo_allocator *a, unsigned char *out, uint32_t count, const float *normals,
                                       int bits)
{
#ifdef GEO_HAVE_MESHOPT
    float *four = geo_alloc_array(a, (uint64_t)count * 4 + 4, sizeof *four);
    if (!four)
        return geo_fail_oom();
    for (size_t i = 0; i < count; i++) {
        for (int k = 0; k < 3; k++)
            four[i * 4 + k] = normals[i * 3 + k];
        four[i * 4 + 3] = 0.0f; /* normals have no w: the decoder keeps this byte as it is */
    }
    meshopt_encodeFilterOct(out, count, 4, bits, four);
    geo_free_array(a, four, (uint64_t)count * 4 + 4, sizeof *four);
    return GEO_OK;
#else
    (void)a, (void)out, (void)count, (void)normals, (void)bits;
    return geo_fail(GEO_ERR_UNSUPPORTED, "EXT_meshopt_compression: this build has no libmeshoptimizer "
                                         "(install libmeshoptimizer-dev and rebuild)");
#endif
}
