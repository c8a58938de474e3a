/* glTF accessors (glTF 2.0 §3.6.2): typed, possibly strided, normalized or
 * sparse views of buffer data, decoded to floats or 32-bit indices. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "internal/error.h"
#include "internal/gltf.h"

uint32_t geo_gltf_component_size(uint32_t type)
{
    switch (type) {
    case GEO_GLTF_BYTE:
    case GEO_GLTF_UNSIGNED_BYTE: return 1;
    case GEO_GLTF_SHORT:
    case GEO_GLTF_UNSIGNED_SHORT: return 2;
    case GEO_GLTF_UNSIGNED_INT:
    case GEO_GLTF_FLOAT: return 4;
    default: return 0;
    }
}

/* Bytes one element occupies (geometry accessors are SCALAR or VECn, so
 * the column padding of matrices never applies). */
static uint64_t element_size(const geo_gltf_accessor *a)
{
    return (uint64_t)geo_gltf_component_size(a->component_type) * a->components;
}

static geo_status check_range(const geo_gltf_ctx *c, const char *path, const char *what, uint64_t count,
                              uint64_t stride, uint64_t elem, const geo_gltf_bytes *bytes)
{
    if (count == 0)
        return GEO_OK;
    /* (count - 1) * stride + elem <= size, without overflow */
    uint64_t last = count - 1;
    if (stride && last > (bytes->size / stride))
        goto beyond;
    uint64_t end = last * stride;
    if (end > bytes->size || elem > bytes->size - end)
        goto beyond;
    return GEO_OK;
beyond:
    return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "%s: %llu elements of %llu bytes (stride %llu) need more than the %llu bytes of its buffer view",
                         what, (unsigned long long)count, (unsigned long long)elem, (unsigned long long)stride,
                         (unsigned long long)bytes->size);
}

geo_status geo_gltf_accessor_check(const geo_gltf_ctx *c, const geo_gltf_accessor *a, const char *path)
{
    uint32_t cs = geo_gltf_component_size(a->component_type);
    if (!cs)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "componentType %u is not a glTF component type",
                             a->component_type);
    if (a->components == 0 || a->components > 4)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "%u components per element", a->components);
    if (a->normalized && (a->component_type == GEO_GLTF_FLOAT || a->component_type == GEO_GLTF_UNSIGNED_INT))
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "normalized %s components",
                             a->component_type == GEO_GLTF_FLOAT ? "float" : "unsigned int");
    if (a->count == 0)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "count 0 (glTF accessors hold at least one element)");
    uint64_t elem = element_size(a);
    if (a->stride && (a->stride < elem || a->stride % cs))
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "byteStride %u does not fit elements of %llu bytes",
                             a->stride, (unsigned long long)elem);
    if (a->data.data) {
        geo_status s = check_range(c, path, "data", a->count, a->stride ? a->stride : elem, elem, &a->data);
        if (s)
            return s;
    } else if (a->count > c->memory_limit / elem) {
        return geo_gltf_fail(c, GEO_ERR_LIMIT, path, "count %llu above the memory limit",
                             (unsigned long long)a->count);
    }
    if (a->sparse_count) {
        if (a->sparse_count > a->count)
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "sparse.count %llu above count %llu",
                                 (unsigned long long)a->sparse_count, (unsigned long long)a->count);
        uint32_t is = geo_gltf_component_size(a->sparse_index_type);
        if (a->sparse_index_type != GEO_GLTF_UNSIGNED_BYTE && a->sparse_index_type != GEO_GLTF_UNSIGNED_SHORT &&
            a->sparse_index_type != GEO_GLTF_UNSIGNED_INT)
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "sparse.indices.componentType %u is not unsigned",
                                 a->sparse_index_type);
        geo_status s = check_range(c, path, "sparse.indices", a->sparse_count, is, is, &a->sparse_indices);
        if (!s)
            s = check_range(c, path, "sparse.values", a->sparse_count, elem, elem, &a->sparse_values);
        if (s)
            return s;
    }
    return GEO_OK;
}

static double component(const unsigned char *p, uint32_t type, bool normalized)
{
    switch (type) {
    case GEO_GLTF_BYTE: {
        int8_t v = (int8_t)p[0];
        return normalized ? fmax(v / 127.0, -1.0) : v;
    }
    case GEO_GLTF_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case GEO_GLTF_SHORT: {
        int16_t v = (int16_t)(uint16_t)(p[0] | p[1] << 8);
        return normalized ? fmax(v / 32767.0, -1.0) : v;
    }
    case GEO_GLTF_UNSIGNED_SHORT: {
        uint16_t v = (uint16_t)(p[0] | p[1] << 8);
        return normalized ? v / 65535.0 : v;
    }
    case GEO_GLTF_UNSIGNED_INT:
        return (double)((uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24);
    default: {
        uint32_t bits = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
        float f;
        memcpy(&f, &bits, 4);
        return f;
    }
    }
}

/* One element's components into out[0 .. components). */
static void decode_element(const geo_gltf_accessor *a, const unsigned char *p, float *out)
{
    uint32_t cs = geo_gltf_component_size(a->component_type);
    if (a->component_type == GEO_GLTF_FLOAT) {
        /* floats are copied, not converted through double: bit-exact, NaN payloads included */
        for (uint32_t k = 0; k < a->components; k++) {
            uint32_t bits = (uint32_t)p[4 * k] | (uint32_t)p[4 * k + 1] << 8 | (uint32_t)p[4 * k + 2] << 16 |
                            (uint32_t)p[4 * k + 3] << 24;
            memcpy(&out[k], &bits, 4);
        }
        return;
    }
    for (uint32_t k = 0; k < a->components; k++)
        out[k] = (float)component(p + (size_t)k * cs, a->component_type, a->normalized);
}

static uint64_t sparse_index(const geo_gltf_accessor *a, uint64_t i)
{
    const unsigned char *p = a->sparse_indices.data;
    uint32_t is = geo_gltf_component_size(a->sparse_index_type);
    return (uint64_t)component(p + i * is, a->sparse_index_type, false);
}

/* The accessor's bounds, and its sparse indices in range and increasing
 * (checked before anything is written, so the decoders can trust them). */
static geo_status check_with_sparse(const geo_gltf_ctx *c, const geo_gltf_accessor *a, const char *path)
{
    geo_status s = geo_gltf_accessor_check(c, a, path);
    if (s)
        return s;
    uint64_t previous = 0;
    for (uint64_t i = 0; i < a->sparse_count; i++) {
        uint64_t target = sparse_index(a, i);
        if (target >= a->count || (i && target <= previous))
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path,
                                 "sparse.indices[%llu] = %llu is out of range (%llu elements) or not increasing",
                                 (unsigned long long)i, (unsigned long long)target, (unsigned long long)a->count);
        previous = target;
    }
    return GEO_OK;
}

geo_status geo_gltf_accessor_floats(const geo_gltf_ctx *c, const geo_gltf_accessor *a, const char *path, float *out)
{
    geo_status s = check_with_sparse(c, a, path);
    if (s)
        return s;
    uint64_t elem = element_size(a), stride = a->stride ? a->stride : elem;
    size_t n = a->components;
    if (a->data.data)
        for (uint64_t i = 0; i < a->count; i++)
            decode_element(a, a->data.data + i * stride, out + i * n);
    else
        memset(out, 0, (size_t)a->count * n * sizeof *out);
    for (uint64_t i = 0; i < a->sparse_count; i++)
        decode_element(a, a->sparse_values.data + i * elem, out + sparse_index(a, i) * n);
    return GEO_OK;
}

geo_status geo_gltf_accessor_uints(const geo_gltf_ctx *c, const geo_gltf_accessor *a, const char *path,
                                   uint32_t *out)
{
    if (a->components != 1)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "indices must be SCALAR, not %u components",
                             a->components);
    if (a->component_type != GEO_GLTF_UNSIGNED_BYTE && a->component_type != GEO_GLTF_UNSIGNED_SHORT &&
        a->component_type != GEO_GLTF_UNSIGNED_INT)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "indices of componentType %u (not unsigned)",
                             a->component_type);
    if (a->normalized)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "normalized indices");
    geo_status s = check_with_sparse(c, a, path);
    if (s)
        return s;
    uint64_t elem = geo_gltf_component_size(a->component_type), stride = a->stride ? a->stride : elem;
    if (a->data.data)
        for (uint64_t i = 0; i < a->count; i++)
            out[i] = (uint32_t)component(a->data.data + i * stride, a->component_type, false);
    else
        memset(out, 0, (size_t)a->count * sizeof *out);
    for (uint64_t i = 0; i < a->sparse_count; i++)
        out[sparse_index(a, i)] = (uint32_t)component(a->sparse_values.data + i * elem, a->component_type, false);
    return GEO_OK;
}

static uint32_t type_components(const char *type)
{
    static const struct {
        const char *name;
        uint32_t n;
    } types[] = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT2", 4}, {"MAT3", 9}, {"MAT4", 16}};
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
        if (strcmp(type, types[i].name) == 0)
            return types[i].n;
    return 0;
}

/* The bytes of bufferViews[view] from `offset` on. */
static geo_status view_bytes(const geo_gltf_ctx *c, int32_t view, uint64_t offset, const char *path,
                             geo_gltf_bytes *out, uint32_t *stride)
{
    const geo_gltf_view *v = &c->views[view];
    if (offset > v->bytes.size)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "byteOffset %llu beyond buffer view %d (%llu bytes)",
                             (unsigned long long)offset, view, (unsigned long long)v->bytes.size);
    out->data = v->bytes.data + offset;
    out->size = v->bytes.size - offset;
    if (stride)
        *stride = v->stride;
    return GEO_OK;
}

static geo_status read_sparse(const geo_gltf_ctx *c, json_t *sparse, const char *path, geo_gltf_accessor *a)
{
    char where[96];
    snprintf(where, sizeof where, "%s.sparse", path);
    uint64_t count = 0, offset = 0, type = 0;
    json_t *indices, *values;
    int32_t view;
    geo_status s = geo_gltf_get_uint(c, sparse, "count", where, true, UINT64_MAX >> 1, &count);
    if (!s)
        s = geo_gltf_get_object(c, sparse, "indices", where, &indices);
    if (!s)
        s = geo_gltf_get_object(c, sparse, "values", where, &values);
    if (!s && (!indices || !values))
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "needs indices and values");
    if (s)
        return s;
    a->sparse_count = count;
    snprintf(where, sizeof where, "%s.sparse.indices", path);
    s = geo_gltf_get_index(c, indices, "bufferView", where, c->view_count, "buffer view", &view);
    if (!s && view < 0)
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "no bufferView");
    if (!s)
        s = geo_gltf_get_uint(c, indices, "byteOffset", where, false, UINT64_MAX >> 1, &offset);
    if (!s)
        s = geo_gltf_get_uint(c, indices, "componentType", where, true, UINT32_MAX, &type);
    if (!s)
        s = view_bytes(c, view, offset, where, &a->sparse_indices, NULL);
    if (s)
        return s;
    a->sparse_index_type = (uint32_t)type;
    snprintf(where, sizeof where, "%s.sparse.values", path);
    offset = 0;
    s = geo_gltf_get_index(c, values, "bufferView", where, c->view_count, "buffer view", &view);
    if (!s && view < 0)
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "no bufferView");
    if (!s)
        s = geo_gltf_get_uint(c, values, "byteOffset", where, false, UINT64_MAX >> 1, &offset);
    if (!s)
        s = view_bytes(c, view, offset, where, &a->sparse_values, NULL);
    return s;
}

geo_status geo_gltf_accessor_get(const geo_gltf_ctx *c, uint32_t index, geo_gltf_accessor *a)
{
    char path[64];
    snprintf(path, sizeof path, "accessors[%u]", index);
    json_t *obj = json_array_get(json_object_get(c->root, "accessors"), index);
    memset(a, 0, sizeof *a);
    uint64_t type = 0, count = 0, offset = 0;
    const char *kind;
    bool normalized = false;
    int32_t view;
    json_t *sparse;
    geo_status s = geo_gltf_get_uint(c, obj, "componentType", path, true, UINT32_MAX, &type);
    if (!s)
        s = geo_gltf_get_uint(c, obj, "count", path, true, UINT64_MAX >> 1, &count);
    if (!s)
        s = geo_gltf_get_string(c, obj, "type", path, &kind);
    if (!s && !kind)
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "no type");
    if (!s && !type_components(kind))
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "type '%.32s' is not a glTF accessor type", kind);
    if (!s && type_components(kind) > 4)
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "type %s where geometry needs SCALAR or VECn", kind);
    if (!s)
        s = geo_gltf_get_bool(c, obj, "normalized", path, &normalized);
    if (!s)
        s = geo_gltf_get_uint(c, obj, "byteOffset", path, false, UINT64_MAX >> 1, &offset);
    if (!s)
        s = geo_gltf_get_index(c, obj, "bufferView", path, c->view_count, "buffer view", &view);
    if (!s)
        s = geo_gltf_get_object(c, obj, "sparse", path, &sparse);
    if (s)
        return s;
    a->component_type = (uint32_t)type;
    a->components = type_components(kind);
    a->normalized = normalized;
    a->count = count;
    if (view >= 0)
        s = view_bytes(c, view, offset, path, &a->data, &a->stride);
    if (!s && sparse)
        s = read_sparse(c, sparse, path, a);
    if (!s)
        s = geo_gltf_accessor_check(c, a, path);
    return s;
}
