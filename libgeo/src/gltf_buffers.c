/* The bytes behind a glTF: the GLB container (glTF 2.0 §4.4), data URIs
 * (base64), external files beside the .gltf, buffers and buffer views. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/gltf.h"

static uint32_t le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

geo_status geo_gltf_parse_glb(geo_gltf_ctx *c, const unsigned char *data, size_t size, const char **json,
                              size_t *json_size)
{
    enum { MAGIC = 0x46546C67u, CHUNK_JSON = 0x4E4F534Au, CHUNK_BIN = 0x004E4942u };
    if (size < 12)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, "", "truncated GLB: %zu bytes, the header needs 12", size);
    if (le32(data) != MAGIC)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, "", "not a GLB file (no 'glTF' magic)");
    uint32_t version = le32(data + 4), length = le32(data + 8);
    if (version != 2)
        return geo_gltf_fail(c, GEO_ERR_UNSUPPORTED, "", "GLB version %u (only 2 is supported)", version);
    if (length > size)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, "", "truncated GLB: the header declares %u bytes, the file has %zu",
                             length, size);
    *json = NULL;
    c->glb_bin.data = NULL;
    c->glb_bin.size = 0;
    uint64_t at = 12;
    for (uint32_t chunk = 0; at < length; chunk++) {
        if (length - at < 8)
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, "", "truncated GLB: chunk %u header at byte %llu", chunk,
                                 (unsigned long long)at);
        uint32_t chunk_length = le32(data + at), type = le32(data + at + 4);
        at += 8;
        if (chunk_length > length - at)
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, "",
                                 "GLB chunk %u declares %u bytes, only %llu remain in the file", chunk, chunk_length,
                                 (unsigned long long)(length - at));
        if (chunk == 0) {
            if (type != CHUNK_JSON)
                return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, "", "GLB: the first chunk is not JSON");
            *json = (const char *)data + at;
            *json_size = chunk_length;
        } else if (chunk == 1 && type == CHUNK_BIN) {
            c->glb_bin.data = data + at;
            c->glb_bin.size = chunk_length;
        }
        at += chunk_length;
    }
    if (!*json)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, "", "GLB without a JSON chunk");
    return GEO_OK;
}

static int base64_value(unsigned char ch)
{
    if (ch >= 'A' && ch <= 'Z')
        return ch - 'A';
    if (ch >= 'a' && ch <= 'z')
        return ch - 'a' + 26;
    if (ch >= '0' && ch <= '9')
        return ch - '0' + 52;
    if (ch == '+')
        return 62;
    if (ch == '/')
        return 63;
    return -1;
}

geo_status geo_gltf_decode_data_uri(const geo_gltf_ctx *c, const char *uri, const char *path, unsigned char **out,
                                    size_t *size)
{
    const char *comma = strchr(uri, ',');
    if (!comma)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "data URI without a ','");
    size_t header = (size_t)(comma - uri);
    if (header < 7 || strncmp(comma - 7, ";base64", 7) != 0)
        return geo_gltf_fail(c, GEO_ERR_UNSUPPORTED, path, "data URI that is not base64");
    const char *text = comma + 1;
    size_t n = strlen(text);
    /* Padding only at the end: strip it, then every character must be of the alphabet. */
    size_t end = n;
    while (end > 0 && n - end < 2 && text[end - 1] == '=')
        end--;
    if (end % 4 == 1)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "bad base64: %zu characters cannot encode whole bytes",
                             end);
    size_t bytes = end / 4 * 3 + (end % 4 == 3 ? 2 : end % 4 == 2 ? 1 : 0);
    unsigned char *data = geo_alloc(c->allocator, bytes);
    if (!data)
        return geo_fail_oom();
    size_t o = 0;
    uint32_t acc = 0;
    int bits = 0;
    for (size_t i = 0; i < end; i++) {
        int v = base64_value((unsigned char)text[i]);
        if (v < 0) {
            geo_free(c->allocator, data, bytes);
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "bad base64: character %zu (0x%02x) of the data",
                                 i, (unsigned char)text[i]);
        }
        acc = (acc << 6) | (uint32_t)v;
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            data[o++] = (unsigned char)(acc >> bits);
            acc &= (1u << bits) - 1;
        }
    }
    *out = data;
    *size = bytes;
    return GEO_OK;
}

static int hex_value(char ch)
{
    if (ch >= '0' && ch <= '9')
        return ch - '0';
    if (ch >= 'a' && ch <= 'f')
        return ch - 'a' + 10;
    if (ch >= 'A' && ch <= 'F')
        return ch - 'A' + 10;
    return -1;
}

geo_status geo_gltf_read_uri_file(const geo_gltf_ctx *c, const char *uri, const char *path, unsigned char **out,
                                  size_t *size)
{
    const char *colon = strchr(uri, ':'), *slash = strchr(uri, '/');
    if (colon && (!slash || colon < slash))
        return geo_gltf_fail(c, GEO_ERR_UNSUPPORTED, path, "URI '%.64s' is not a relative file reference", uri);
    if (uri[0] == '/')
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "URI '%.64s' is an absolute path", uri);
    char file[4096];
    size_t used = 0;
    if (c->base_dir && c->base_dir[0]) {
        int k = snprintf(file, sizeof file, "%s/", c->base_dir);
        if (k < 0 || (size_t)k >= sizeof file)
            return geo_gltf_fail(c, GEO_ERR_IO, path, "path too long");
        used = (size_t)k;
    }
    for (const char *p = uri; *p; p++) {
        char ch = *p;
        if (ch == '%' && hex_value(p[1]) >= 0 && hex_value(p[2]) >= 0) {
            ch = (char)(hex_value(p[1]) * 16 + hex_value(p[2]));
            p += 2;
        }
        if (ch == '\0' || used + 1 >= sizeof file)
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "bad file URI '%.64s'", uri);
        file[used++] = ch;
    }
    file[used] = '\0';
    FILE *in = fopen(file, "rb");
    if (!in)
        return geo_gltf_fail(c, GEO_ERR_IO, path, "cannot open %s: %s", file, strerror(errno));
    struct stat st;
    if (fstat(fileno(in), &st) != 0 || !S_ISREG(st.st_mode)) {
        fclose(in);
        return geo_gltf_fail(c, GEO_ERR_IO, path, "%s is not a regular file", file);
    }
    if ((uint64_t)st.st_size > c->memory_limit) {
        fclose(in);
        return geo_gltf_fail(c, GEO_ERR_LIMIT, path, "%s holds %llu bytes, above the memory limit (%llu)", file,
                             (unsigned long long)st.st_size, (unsigned long long)c->memory_limit);
    }
    size_t n = (size_t)st.st_size;
    unsigned char *data = geo_alloc(c->allocator, n);
    if (!data) {
        fclose(in);
        return geo_fail_oom();
    }
    size_t got = n ? fread(data, 1, n, in) : 0;
    int err = errno;
    fclose(in);
    if (got != n) {
        geo_free(c->allocator, data, n);
        return geo_gltf_fail(c, GEO_ERR_IO, path, "cannot read %s: %s", file, strerror(err));
    }
    *out = data;
    *size = n;
    return GEO_OK;
}

static geo_status load_buffer(geo_gltf_ctx *c, json_t *obj, uint32_t index)
{
    char path[64];
    snprintf(path, sizeof path, "buffers[%u]", index);
    geo_gltf_buffer *b = &c->buffers[index];
    uint64_t length = 0;
    const char *uri;
    geo_status s = geo_gltf_get_uint(c, obj, "byteLength", path, true, UINT64_MAX >> 1, &length);
    if (!s)
        s = geo_gltf_get_string(c, obj, "uri", path, &uri);
    if (s)
        return s;
    char uri_path[80];
    snprintf(uri_path, sizeof uri_path, "%s.uri", path);
    if (!uri && geo_gltf_is_meshopt_fallback(obj)) {
        /* EXT_meshopt_compression's placeholder: its views are decoded from
         * other buffers, and a view that is not has no data. */
        b->fallback = true;
        b->bytes.data = NULL;
        b->bytes.size = length;
        return GEO_OK;
    }
    if (!uri) {
        if (index != 0 || !c->glb_bin.data)
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "no uri and no GLB BIN chunk to refer to");
        b->bytes = c->glb_bin;
    } else {
        size_t size = 0;
        s = strncmp(uri, "data:", 5) == 0 ? geo_gltf_decode_data_uri(c, uri, uri_path, &b->owned, &size)
                                          : geo_gltf_read_uri_file(c, uri, uri_path, &b->owned, &size);
        if (s)
            return s;
        b->owned_size = size;
        b->bytes.data = b->owned;
        b->bytes.size = size;
    }
    if (b->bytes.size < length)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "byteLength %llu, but the data holds %llu bytes",
                             (unsigned long long)length, (unsigned long long)b->bytes.size);
    b->bytes.size = length;
    return GEO_OK;
}

static geo_status load_view(geo_gltf_ctx *c, json_t *obj, uint32_t index)
{
    char path[64];
    snprintf(path, sizeof path, "bufferViews[%u]", index);
    int32_t buffer;
    uint64_t offset = 0, length = 0, stride = 0;
    geo_status s = geo_gltf_get_index(c, obj, "buffer", path, c->buffer_count, "buffer", &buffer);
    if (!s && buffer < 0)
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "no buffer");
    if (!s)
        s = geo_gltf_get_uint(c, obj, "byteOffset", path, false, UINT64_MAX >> 1, &offset);
    if (!s)
        s = geo_gltf_get_uint(c, obj, "byteLength", path, true, UINT64_MAX >> 1, &length);
    if (!s)
        s = geo_gltf_get_uint(c, obj, "byteStride", path, false, 252, &stride);
    if (s)
        return s;
    if (stride && stride < 4)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "byteStride %llu below 4", (unsigned long long)stride);
    const geo_gltf_bytes *in = &c->buffers[buffer].bytes;
    if (offset > in->size || length > in->size - offset)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path,
                             "bytes %llu to %llu beyond buffer %d (%llu bytes)", (unsigned long long)offset,
                             (unsigned long long)(offset + length), buffer, (unsigned long long)in->size);
    geo_gltf_view *v = &c->views[index];
    v->stride = (uint32_t)stride;
    json_t *ext = json_object_get(obj, "extensions");
    json_t *meshopt = json_is_object(ext) ? json_object_get(ext, "EXT_meshopt_compression") : NULL;
    if (meshopt && geo_gltf_meshopt_supported())
        return geo_gltf_decode_meshopt_view(c, meshopt, path, length, v);
    if (c->buffers[buffer].fallback)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path,
                             "refers to buffer %d, a fallback without data, and is not compressed", buffer);
    v->bytes.data = in->data + offset;
    v->bytes.size = length;
    return GEO_OK;
}

geo_status geo_gltf_load_buffers(geo_gltf_ctx *c)
{
    json_t *buffers, *views;
    uint32_t nb, nv;
    geo_status s = geo_gltf_top_array(c, "buffers", &buffers, &nb);
    if (!s)
        s = geo_gltf_top_array(c, "bufferViews", &views, &nv);
    if (s)
        return s;
    c->buffers = geo_alloc_zeroed(c->allocator, geo_array_bytes(nb, sizeof *c->buffers));
    if (!c->buffers)
        return geo_fail_oom();
    c->buffer_count = nb;
    for (uint32_t i = 0; i < nb && !s; i++)
        s = load_buffer(c, json_array_get(buffers, i), i);
    if (s)
        return s;
    c->views = geo_alloc_zeroed(c->allocator, geo_array_bytes(nv, sizeof *c->views));
    if (!c->views)
        return geo_fail_oom();
    c->view_count = nv;
    for (uint32_t i = 0; i < nv && !s; i++)
        s = load_view(c, json_array_get(views, i), i);
    return s;
}

void geo_gltf_free_buffers(geo_gltf_ctx *c)
{
    for (uint32_t i = 0; i < c->buffer_count; i++)
        geo_free(c->allocator, c->buffers[i].owned, c->buffers[i].owned_size);
    for (uint32_t i = 0; i < c->view_count; i++)
        geo_free(c->allocator, c->views[i].owned, c->views[i].owned_size);
    geo_free_array(c->allocator, c->buffers, c->buffer_count, sizeof *c->buffers);
    geo_free_array(c->allocator, c->views, c->view_count, sizeof *c->views);
    c->buffers = NULL;
    c->views = NULL;
    c->buffer_count = c->view_count = 0;
}
