/* JSON access for the glTF reader through jansson (Debian libjansson-dev),
 * which reports the line and column of malformed JSON. Every getter names
 * the JSON path of a member of the wrong type or range. */
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/gltf.h"

geo_status geo_gltf_fail(const geo_gltf_ctx *c, geo_status status, const char *path, const char *format, ...)
{
    char message[512];
    va_list args;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    if (path && path[0])
        return geo_fail(status, "%s: %s: %s", c->name, path, message);
    return geo_fail(status, "%s: %s", c->name, message);
}

geo_status geo_gltf_parse_json(geo_gltf_ctx *c, const char *text, size_t size)
{
    json_error_t error;
    /* A key given twice is ambiguous (which one is the file's?): refused. */
    c->root = json_loadb(text, size, JSON_REJECT_DUPLICATES, &error);
    if (!c->root)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%d:%d: malformed JSON: %s", c->name, error.line, error.column,
                        error.text);
    if (!json_is_object(c->root))
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, "", "the JSON top level is not an object");
    return GEO_OK;
}

static const char *type_name(const json_t *v)
{
    switch (json_typeof(v)) {
    case JSON_OBJECT: return "an object";
    case JSON_ARRAY: return "an array";
    case JSON_STRING: return "a string";
    case JSON_INTEGER:
    case JSON_REAL: return "a number";
    case JSON_TRUE:
    case JSON_FALSE: return "a boolean";
    default: return "null";
    }
}

static geo_status wrong_type(const geo_gltf_ctx *c, const char *path, const char *key, const json_t *v,
                             const char *expected)
{
    char where[320];
    snprintf(where, sizeof where, "%s%s%s", path, path[0] ? "." : "", key);
    return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "expected %s, got %s", expected, type_name(v));
}

geo_status geo_gltf_get_object(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path, json_t **out)
{
    json_t *v = json_object_get(obj, key);
    *out = NULL;
    if (!v)
        return GEO_OK;
    if (!json_is_object(v))
        return wrong_type(c, path, key, v, "an object");
    *out = v;
    return GEO_OK;
}

geo_status geo_gltf_get_array(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path, json_t **out)
{
    json_t *v = json_object_get(obj, key);
    *out = NULL;
    if (!v)
        return GEO_OK;
    if (!json_is_array(v))
        return wrong_type(c, path, key, v, "an array");
    *out = v;
    return GEO_OK;
}

geo_status geo_gltf_get_string(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path,
                               const char **out)
{
    json_t *v = json_object_get(obj, key);
    *out = NULL;
    if (!v)
        return GEO_OK;
    if (!json_is_string(v))
        return wrong_type(c, path, key, v, "a string");
    *out = json_string_value(v);
    return GEO_OK;
}

geo_status geo_gltf_get_uint(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path, bool required,
                             uint64_t max, uint64_t *out)
{
    json_t *v = json_object_get(obj, key);
    char where[320];
    snprintf(where, sizeof where, "%s%s%s", path, path[0] ? "." : "", key);
    if (!v) {
        if (required)
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "missing");
        return GEO_OK;
    }
    if (!json_is_integer(v))
        return wrong_type(c, path, key, v, "an integer");
    json_int_t n = json_integer_value(v);
    if (n < 0 || (uint64_t)n > max)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "%lld out of range (0 to %llu)", (long long)n,
                             (unsigned long long)max);
    *out = (uint64_t)n;
    return GEO_OK;
}

geo_status geo_gltf_get_index(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path, uint32_t count,
                              const char *what, int32_t *out)
{
    json_t *v = json_object_get(obj, key);
    *out = GEO_SCENE_NONE;
    if (!v)
        return GEO_OK;
    if (!json_is_integer(v))
        return wrong_type(c, path, key, v, "an index");
    json_int_t n = json_integer_value(v);
    if (n < 0 || n >= (json_int_t)count) {
        char where[320];
        snprintf(where, sizeof where, "%s%s%s", path, path[0] ? "." : "", key);
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "%s %lld out of range (%u %s%s)", what, (long long)n,
                             count, what, count == 1 ? "" : "s");
    }
    *out = (int32_t)n;
    return GEO_OK;
}

static bool float_value(const json_t *v, float *out)
{
    double d = json_number_value(v);
    if (!isfinite(d) || fabs(d) > FLT_MAX)
        return false;
    *out = (float)d;
    return true;
}

geo_status geo_gltf_get_number(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path, float *out)
{
    json_t *v = json_object_get(obj, key);
    if (!v)
        return GEO_OK;
    if (!json_is_number(v))
        return wrong_type(c, path, key, v, "a number");
    if (!float_value(v, out)) {
        char where[320];
        snprintf(where, sizeof where, "%s%s%s", path, path[0] ? "." : "", key);
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "number outside the float range");
    }
    return GEO_OK;
}

geo_status geo_gltf_get_bool(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path, bool *out)
{
    json_t *v = json_object_get(obj, key);
    if (!v)
        return GEO_OK;
    if (!json_is_boolean(v))
        return wrong_type(c, path, key, v, "a boolean");
    *out = json_is_true(v);
    return GEO_OK;
}

geo_status geo_gltf_get_floats(const geo_gltf_ctx *c, json_t *obj, const char *key, const char *path, float *out,
                               size_t n)
{
    json_t *v = json_object_get(obj, key);
    if (!v)
        return GEO_OK;
    char where[320];
    snprintf(where, sizeof where, "%s%s%s", path, path[0] ? "." : "", key);
    if (!json_is_array(v) || json_array_size(v) != n)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "expected an array of %zu numbers", n);
    for (size_t i = 0; i < n; i++) {
        json_t *e = json_array_get(v, i);
        if (!json_is_number(e) || !float_value(e, &out[i]))
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "element %zu is not a finite float", i);
    }
    return GEO_OK;
}

geo_status geo_gltf_top_array(const geo_gltf_ctx *c, const char *key, json_t **out, uint32_t *count)
{
    geo_status s = geo_gltf_get_array(c, c->root, key, "", out);
    *count = 0;
    if (s || !*out)
        return s;
    size_t n = json_array_size(*out);
    if (n > INT32_MAX)
        return geo_gltf_fail(c, GEO_ERR_LIMIT, key, "%zu elements", n);
    for (size_t i = 0; i < n; i++)
        if (!json_is_object(json_array_get(*out, i))) {
            char where[96];
            snprintf(where, sizeof where, "%s[%zu]", key, i);
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "expected an object, got %s",
                                 type_name(json_array_get(*out, i)));
        }
    *count = (uint32_t)n;
    return GEO_OK;
}

geo_status geo_gltf_alloc_array(const geo_gltf_ctx *c, uint32_t count, size_t size, const char *what, void **out)
{
    *out = NULL;
    if (!count)
        return GEO_OK;
    if (geo_array_bytes(count, size) > c->memory_limit)
        return geo_fail(GEO_ERR_LIMIT, "%s: %u %s are above the memory limit", c->name, count, what);
    *out = geo_alloc_zeroed(c->allocator, geo_array_bytes(count, size));
    return *out ? GEO_OK : geo_fail_oom();
}

geo_status geo_gltf_strdup(const geo_gltf_ctx *c, const char *s, char **out)
{
    *out = NULL;
    if (!s)
        return GEO_OK;
    *out = geo_strdup(c->allocator, s);
    return *out ? GEO_OK : geo_fail_oom();
}
