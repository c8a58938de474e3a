/* EXT_meshopt_compression: buffer views stored as meshoptimizer's vertex or
 * index codec output, with an optional filter (octahedral normals,
 * quaternions, exponential floats), decoded by libmeshoptimizer (Debian
 * libmeshoptimizer-dev), whose decoders check their input's bounds. */
#include <stdio.h>
#include <string.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/gltf.h"

#ifdef GEO_HAVE_MESHOPT
#include <meshoptimizer.h>
#endif

bool geo_gltf_meshopt_supported(void)
{
#ifdef GEO_HAVE_MESHOPT
    return true;
#else
    return false;
#endif
}

bool geo_gltf_is_meshopt_fallback(json_t *buffer)
{
    json_t *ext = json_object_get(buffer, "extensions");
    json_t *m = json_is_object(ext) ? json_object_get(ext, "EXT_meshopt_compression") : NULL;
    return json_is_object(m) && json_is_true(json_object_get(m, "fallback"));
}

geo_status geo_gltf_decode_meshopt_view(geo_gltf_ctx *c, json_t *ext, const char *path, uint64_t byte_length,
                                        geo_gltf_view *v)
{
    char where[128];
    snprintf(where, sizeof where, "%s.extensions.EXT_meshopt_compression", path);
    if (!json_is_object(ext))
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "expected an object");
#ifndef GEO_HAVE_MESHOPT
    (void)byte_length, (void)v;
    return geo_gltf_fail(c, GEO_ERR_UNSUPPORTED, where, "built without meshoptimizer (libmeshoptimizer-dev)");
#else
    int32_t buffer;
    uint64_t offset = 0, length = 0, stride = 0, count = 0;
    const char *mode, *filter;
    geo_status s = geo_gltf_get_index(c, ext, "buffer", where, c->buffer_count, "buffer", &buffer);
    if (!s && buffer < 0)
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "no buffer");
    if (!s)
        s = geo_gltf_get_uint(c, ext, "byteOffset", where, false, UINT64_MAX >> 1, &offset);
    if (!s)
        s = geo_gltf_get_uint(c, ext, "byteLength", where, true, UINT64_MAX >> 1, &length);
    if (!s)
        s = geo_gltf_get_uint(c, ext, "byteStride", where, true, 256, &stride);
    if (!s)
        s = geo_gltf_get_uint(c, ext, "count", where, true, UINT32_MAX, &count);
    if (!s)
        s = geo_gltf_get_string(c, ext, "mode", where, &mode);
    if (!s)
        s = geo_gltf_get_string(c, ext, "filter", where, &filter);
    if (!s && !mode)
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "no mode");
    if (s)
        return s;
    const geo_gltf_buffer *b = &c->buffers[buffer];
    if (b->fallback || !b->bytes.data)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "buffer %d has no data", buffer);
    if (offset > b->bytes.size || length > b->bytes.size - offset)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "bytes %llu to %llu beyond buffer %d (%llu bytes)",
                             (unsigned long long)offset, (unsigned long long)(offset + length), buffer,
                             (unsigned long long)b->bytes.size);
    if (stride == 0 || count * stride != byte_length)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where,
                             "count %llu x byteStride %llu is not the view's byteLength %llu",
                             (unsigned long long)count, (unsigned long long)stride, (unsigned long long)byte_length);
    if (byte_length > c->memory_limit)
        return geo_gltf_fail(c, GEO_ERR_LIMIT, where, "%llu decoded bytes are above the memory limit",
                             (unsigned long long)byte_length);
    bool attributes = strcmp(mode, "ATTRIBUTES") == 0, triangles = strcmp(mode, "TRIANGLES") == 0,
         indices = strcmp(mode, "INDICES") == 0;
    if (!attributes && !triangles && !indices)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "mode '%.32s' (expected ATTRIBUTES, TRIANGLES or INDICES)",
                             mode);
    if (attributes ? stride % 4 != 0 : (stride != 2 && stride != 4))
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "byteStride %llu for mode %s", (unsigned long long)stride,
                             mode);
    if (triangles && count % 3)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "TRIANGLES count %llu is not a multiple of 3",
                             (unsigned long long)count);
    enum { NONE, OCT, QUAT, EXP } f = NONE;
    if (filter && strcmp(filter, "NONE") != 0) {
        if (strcmp(filter, "OCTAHEDRAL") == 0 && (stride == 4 || stride == 8))
            f = OCT;
        else if (strcmp(filter, "QUATERNION") == 0 && stride == 8)
            f = QUAT;
        else if (strcmp(filter, "EXPONENTIAL") == 0)
            f = EXP;
        else
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "filter '%.32s' for byteStride %llu", filter,
                                 (unsigned long long)stride);
        if (!attributes)
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "a filter on mode %s", mode);
    }
    size_t size = (size_t)byte_length;
    unsigned char *out = geo_alloc(c->allocator, size);
    if (!out)
        return geo_fail_oom();
    const unsigned char *src = b->bytes.data + offset;
    int rc = attributes ? meshopt_decodeVertexBuffer(out, (size_t)count, (size_t)stride, src, (size_t)length)
             : triangles ? meshopt_decodeIndexBuffer(out, (size_t)count, (size_t)stride, src, (size_t)length)
                         : meshopt_decodeIndexSequence(out, (size_t)count, (size_t)stride, src, (size_t)length);
    if (rc != 0) {
        geo_free(c->allocator, out, size);
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "malformed %s data (meshoptimizer error %d)", mode, rc);
    }
    if (f == OCT)
        meshopt_decodeFilterOct(out, (size_t)count, (size_t)stride);
    else if (f == QUAT)
        meshopt_decodeFilterQuat(out, (size_t)count, (size_t)stride);
    else if (f == EXP)
        meshopt_decodeFilterExp(out, (size_t)count, (size_t)stride);
    v->owned = out;
    v->owned_size = size;
    v->bytes.data = out;
    v->bytes.size = byte_length;
    return GEO_OK;
#endif
}
