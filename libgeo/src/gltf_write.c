/* The glTF 2.0 writer: a geo_scene as nodes (TRS or matrix, hierarchy,
 * names), scenes and the default scene, meshes whose primitives keep their
 * mode and material, metallic-roughness materials (every factor, texture
 * reference with texCoord / scale / strength and KHR_texture_transform,
 * alpha mode and cutoff, double-sided, KHR_materials_unlit), textures,
 * samplers and images (bytes verbatim, never re-encoded).
 *
 * Geometry: attributes as float accessors (positions, normals, uvs,
 * colours: bit-exact, never quantized; normals made unit length where they
 * are not, as the spec requires), indices as unsigned ints, POSITION with
 * its min / max, every view 4-byte aligned and given its target (glTF 2.0
 * §3.6.2). Primitives of a mesh that share their vertices (vertex_source)
 * share their attribute accessors. A .glb holds the buffer as its BIN chunk
 * and images as buffer views; a .gltf names `<stem>.bin` beside it (written
 * first, atomically), or on stdout embeds the buffer and images as data
 * URIs. Image files (a `uri`) are named as they are: placing them beside
 * the output or reading them for a .glb is the caller's (scene_write.c,
 * gltf_write_mesh.c). geo_mesh outputs come here as a one-node scene
 * (gltf_write_mesh.c). What the scene does not model and was kept verbatim
 * beside it (animations, skins, morph targets: scene_extras.c) goes back
 * in: its accessors first, so that the kept JSON's indices hold. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "geo/draco.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/gltf.h"
#include "internal/gltf_io.h"
#include "internal/output.h"

enum { TARGET_ARRAY_BUFFER = 34962, TARGET_ELEMENT_ARRAY_BUFFER = 34963 };

typedef struct byte_buffer {
    const geo_allocator *a;
    unsigned char *data;
    size_t size, capacity;
} byte_buffer;

static geo_status bb_append(byte_buffer *b, const void *data, size_t n)
{
    if (n > SIZE_MAX - b->size - 4)
        return geo_fail(GEO_ERR_LIMIT, "glTF buffer too large");
    size_t need = b->size + n + 3;
    if (need > b->capacity) {
        size_t cap = b->capacity ? b->capacity : 4096;
        while (cap < need)
            cap = cap > SIZE_MAX / 2 ? need : cap * 2;
        unsigned char *p = geo_realloc(b->a, b->data, b->capacity, cap);
        if (!p)
            return geo_fail_oom();
        b->data = p;
        b->capacity = cap;
    }
    if (n)
        memcpy(b->data + b->size, data, n);
    b->size += n;
    while (b->size % 4) /* every view starts 4-byte aligned */
        b->data[b->size++] = 0;
    return GEO_OK;
}

/* The accessors of one primitive's vertices, -1 when absent. */
typedef struct vertex_ids {
    json_int_t position, normal, uv, color;
} vertex_ids;

/* KHR_mesh_quantization's positions: q = round((p - offset) / scale), the
 * mesh placed in a child node of translation offset and uniform scale
 * `scale` (uniform, so normals keep their directions). */
typedef struct mesh_grid {
    bool on;
    float offset[3];
    float scale;
    uint32_t steps; /* 2^bits - 1 */
} mesh_grid;

typedef struct writer {
    const geo_scene *scene;
    const struct geo_scene_extras *extras; /* kept verbatim, or NULL */
    const geo_write_options *options;
    const geo_gltf_write_options *gltf; /* never NULL */
    const geo_allocator *a;
    bool glb, to_stdout;
    byte_buffer bin;
    json_t *views, *accessors;
    bool used_unlit, used_transform;
    int32_t *texture_map; /* scene texture → written texture, -1 when left out */
    int32_t *image_map;   /* scene image → written image, -1 when left out */
    size_t fallback_size; /* EXT_meshopt_compression: the fallback buffer's length */
    bool used_meshopt, used_draco, used_quantization, warned_colors;
    mesh_grid *grids;     /* per scene mesh: its positions' quantisation grid */
    const mesh_grid *grid; /* the mesh being written's */
    json_t *grid_children; /* the child nodes holding quantised meshes */
    uint32_t grid_nodes;
} writer;

static geo_status json_put(json_t *obj, const char *key, json_t *value)
{
    if (!value)
        return geo_fail_oom();
    return json_object_set_new(obj, key, value) ? geo_fail_oom() : GEO_OK;
}

static geo_status json_push(json_t *arr, json_t *value)
{
    if (!value)
        return geo_fail_oom();
    return json_array_append_new(arr, value) ? geo_fail_oom() : GEO_OK;
}

/* A buffer view of `length` bytes just appended at `offset`; its index. */
static geo_status add_view(writer *w, size_t offset, size_t length, int target, json_int_t *index)
{
    json_t *v = json_pack("{s:i,s:I,s:I}", "buffer", 0, "byteOffset", (json_int_t)offset, "byteLength",
                          (json_int_t)length);
    geo_status s = v ? GEO_OK : geo_fail_oom();
    if (!s && target)
        s = json_put(v, "target", json_integer(target));
    if (s) {
        json_decref(v);
        return s;
    }
    *index = (json_int_t)json_array_size(w->views);
    return json_push(w->views, v);
}

static geo_status add_accessor(writer *w, json_int_t view, int type, size_t count, const char *kind, json_t *min,
                               json_t *max, json_int_t *id)
{
    json_t *a = json_pack("{s:I,s:i,s:I,s:s}", "bufferView", view, "componentType", type, "count",
                          (json_int_t)count, "type", kind);
    if (!a) {
        json_decref(min);
        json_decref(max);
        return geo_fail_oom();
    }
    if (min && max) {
        json_object_set_new(a, "min", min);
        json_object_set_new(a, "max", max);
    } else {
        json_decref(min);
        json_decref(max);
    }
    *id = (json_int_t)json_array_size(w->accessors);
    return json_push(w->accessors, a);
}

/* A buffer view of `count` elements of `stride` bytes: as they are, or
 * (--meshopt) coded into the buffer with the view itself in the fallback
 * buffer (1), which holds no data (EXT_meshopt_compression). `stride`
 * becomes the view's byteStride when `set_stride` (padded elements). */
static geo_status put_view(writer *w, const void *data, size_t count, size_t stride, geo_gltf_meshopt_mode mode,
                           bool set_stride, const char *filter, json_int_t *index)
{
    size_t n = count * stride;
    int target = mode == GEO_GLTF_MESHOPT_ATTRIBUTES ? TARGET_ARRAY_BUFFER : TARGET_ELEMENT_ARRAY_BUFFER;
    geo_status s;
    if (w->gltf->compression != GEO_GLTF_COMPRESS_MESHOPT) {
        size_t offset = w->bin.size;
        s = bb_append(&w->bin, data, n);
        if (!s)
            s = add_view(w, offset, n, target, index);
        if (!s && set_stride)
            s = json_put(json_array_get(w->views, (size_t)*index), "byteStride", json_integer((json_int_t)stride));
        return s;
    }
    unsigned char *code;
    size_t code_size, capacity;
    s = geo_gltf_meshopt_encode(w->a, mode, data, count, stride, &code, &code_size, &capacity);
    if (s)
        return s;
    size_t offset = w->bin.size;
    s = bb_append(&w->bin, code, code_size);
    geo_free(w->a, code, capacity);
    static const char *const modes[] = {"ATTRIBUTES", "TRIANGLES", "INDICES"};
    json_t *ext = s ? NULL
                    : json_pack("{s:i,s:I,s:I,s:I,s:I,s:s}", "buffer", 0, "byteOffset", (json_int_t)offset,
                                "byteLength", (json_int_t)code_size, "byteStride", (json_int_t)stride, "count",
                                (json_int_t)count, "mode", modes[mode]);
    json_t *v = ext ? json_pack("{s:i,s:I,s:I}", "buffer", 1, "byteOffset", (json_int_t)w->fallback_size,
                                "byteLength", (json_int_t)n)
                    : NULL;
    if (!s && (!ext || !v))
        s = geo_fail_oom();
    if (!s && filter) /* the data were filtered before coding (the filter's own encoder) */
        s = json_put(ext, "filter", json_string(filter));
    if (!s && mode == GEO_GLTF_MESHOPT_ATTRIBUTES)
        s = json_put(v, "byteStride", json_integer((json_int_t)stride));
    if (!s)
        s = json_put(v, "target", json_integer(target));
    if (!s)
        s = json_put(v, "extensions", json_pack("{s:O}", "EXT_meshopt_compression", ext));
    json_decref(ext);
    if (s) {
        json_decref(v);
        return s;
    }
    w->fallback_size += (n + 3) & ~(size_t)3;
    w->used_meshopt = true;
    *index = (json_int_t)json_array_size(w->views);
    return json_push(w->views, v);
}

static geo_status add_attribute(writer *w, const float *data, uint32_t count, uint32_t width, const char *kind,
                                bool bounds, json_int_t *id)
{
    json_int_t view = 0;
    geo_status s = put_view(w, data, count, width * sizeof(float), GEO_GLTF_MESHOPT_ATTRIBUTES, false, NULL, &view);
    if (s)
        return s;
    json_t *min = NULL, *max = NULL;
    if (bounds && count) { /* POSITION's min and max are required (§3.7.2.1) */
        float lo[3], hi[3];
        for (int k = 0; k < 3; k++)
            lo[k] = hi[k] = data[k];
        for (size_t i = 0; i < count; i++)
            for (int k = 0; k < 3; k++) {
                float x = data[i * 3 + k];
                lo[k] = x < lo[k] ? x : lo[k];
                hi[k] = x > hi[k] ? x : hi[k];
            }
        min = json_pack("[f,f,f]", (double)lo[0], (double)lo[1], (double)lo[2]);
        max = json_pack("[f,f,f]", (double)hi[0], (double)hi[1], (double)hi[2]);
        if (!min || !max) {
            json_decref(min);
            json_decref(max);
            return geo_fail_oom();
        }
    }
    return add_accessor(w, view, GEO_GLTF_FLOAT, count, kind, min, max, id);
}

/* glTF requires unit NORMALs (the validator allows 5e-5 of error); a mesh's
 * normals may be of any length (OBJ's vn are not normalized by the reader).
 * Normals further than 1e-5 from unit length are normalized in a copy, zero
 * or non-finite ones written as +Z; the others stay bit-exact. *fixed is
 * NULL when none needed it. */
static geo_status unit_normals(const geo_mesh *m, float **fixed, size_t *changed, size_t *zero)
{
    *fixed = NULL;
    *changed = *zero = 0;
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        const float *n = m->normals + (size_t)i * 3;
        double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
        if (fabs(len - 1.0) <= 1e-5)
            continue;
        if (!*fixed) {
            *fixed = geo_alloc_array(m->allocator, (uint64_t)m->vertex_count * 3, sizeof **fixed);
            if (!*fixed)
                return geo_fail_oom();
            memcpy(*fixed, m->normals, (size_t)m->vertex_count * 3 * sizeof **fixed);
        }
        float *f = *fixed + (size_t)i * 3;
        (*changed)++;
        if (!(len > 1e-30) || !isfinite(len)) {
            (*zero)++;
            f[0] = 0.0f, f[1] = 0.0f, f[2] = 1.0f;
        } else {
            for (int k = 0; k < 3; k++)
                f[k] = (float)(n[k] / len);
        }
    }
    return GEO_OK;
}

static void warn(const writer *w, const char *message)
{
    if (w->options->warning_hook)
        w->options->warning_hook(w->options->warning_user, message);
}

/* A KHR_mesh_quantization attribute: `count` elements padded to `stride`
 * bytes (vertex attributes are 4-byte aligned, glTF 2.0 §3.6.2.4). */
static geo_status add_quantized(writer *w, const void *data, uint32_t count, size_t stride, int type, bool normalized,
                                const char *kind, json_t *min, json_t *max, const char *filter, json_int_t *id)
{
    json_int_t view = 0;
    geo_status s = put_view(w, data, count, stride, GEO_GLTF_MESHOPT_ATTRIBUTES, true, filter, &view);
    if (s) {
        json_decref(min);
        json_decref(max);
        return s;
    }
    s = add_accessor(w, view, type, count, kind, min, max, id);
    if (!s && normalized)
        s = json_put(json_array_get(w->accessors, (size_t)*id), "normalized", json_true());
    w->used_quantization = true;
    return s;
}

static int bits_or(int bits, int fallback)
{
    return bits > 0 ? bits : fallback;
}

/* Positions on the mesh's grid as unsigned shorts, with their min / max. */
static geo_status add_quantized_positions(writer *w, const geo_mesh *m, json_int_t *id)
{
    const mesh_grid *g = w->grid;
    uint16_t *q = geo_alloc_array(w->a, (uint64_t)m->vertex_count * 4, sizeof *q);
    if (!q)
        return geo_fail_oom();
    json_int_t lo[3] = {65535, 65535, 65535}, hi[3] = {0, 0, 0};
    for (size_t i = 0; i < m->vertex_count; i++) {
        for (int k = 0; k < 3; k++) {
            double t = ((double)m->positions[i * 3 + k] - g->offset[k]) / g->scale;
            long v = lround(t);
            v = v < 0 ? 0 : v > (long)g->steps ? (long)g->steps : v;
            q[i * 4 + k] = (uint16_t)v;
            lo[k] = v < lo[k] ? v : lo[k];
            hi[k] = v > hi[k] ? v : hi[k];
        }
        q[i * 4 + 3] = 0;
    }
    json_t *min = json_pack("[I,I,I]", lo[0], lo[1], lo[2]), *max = json_pack("[I,I,I]", hi[0], hi[1], hi[2]);
    geo_status s = min && max ? add_quantized(w, q, m->vertex_count, 8, GEO_GLTF_UNSIGNED_SHORT, false, "VEC3", min,
                                              max, NULL, id)
                              : (json_decref(min), json_decref(max), geo_fail_oom());
    geo_free_array(w->a, q, (uint64_t)m->vertex_count * 4, sizeof *q);
    return s;
}

/* Unit normals on a grid of `bits` per component, stored as normalized
 * bytes (shorts above 8 bits). */
static geo_status add_quantized_normals(writer *w, const float *n, uint32_t count, json_int_t *id)
{
    int bits = bits_or(w->gltf->normal_bits, 8);
    bool wide = bits > 8;
    double steps = (double)((1 << (bits - 1)) - 1), full = wide ? 32767.0 : 127.0;
    size_t stride = wide ? 8 : 4;
    unsigned char *buf = geo_alloc_zeroed(w->a, geo_array_bytes(count ? count : 1, stride));
    if (!buf)
        return geo_fail_oom();
    for (size_t i = 0; i < count; i++)
        for (int k = 0; k < 3; k++) {
            double x = n[i * 3 + k];
            x = x < -1.0 ? -1.0 : x > 1.0 ? 1.0 : x;
            long v = lround(round(x * steps) / steps * full);
            if (wide) {
                int16_t h = (int16_t)v;
                memcpy(buf + i * stride + (size_t)k * 2, &h, 2);
            } else {
                buf[i * stride + (size_t)k] = (unsigned char)(int8_t)v;
            }
        }
    geo_status s = GEO_OK;
    const char *filter = NULL;
    if (w->gltf->compression == GEO_GLTF_COMPRESS_MESHOPT && !wide) {
        /* meshopt's octahedral filter: two components of `bits` and a sign,
         * which its codec packs far better than three raw bytes */
        s = geo_gltf_meshopt_filter_oct(w->a, buf, count, n, bits);
        filter = "OCTAHEDRAL";
    }
    if (!s)
        s = add_quantized(w, buf, count, stride, wide ? GEO_GLTF_SHORT : GEO_GLTF_BYTE, true, "VEC3", NULL, NULL,
                          filter, id);
    geo_free(w->a, buf, geo_array_bytes(count ? count : 1, stride));
    return s;
}

static bool in_range(const float *uv, uint32_t count, float lo)
{
    for (size_t i = 0; i < (size_t)count * 2; i++)
        if (!(uv[i] >= lo && uv[i] <= 1.0f))
            return false;
    return true;
}

/* UVs on a grid of `bits` per unit: inside [0, 1] as normalized unsigned
 * shorts, inside [-1, 1] (a map a little past its edges) as normalized
 * shorts, 15 bits a unit. */
static geo_status add_quantized_uvs(writer *w, const float *uv, uint32_t count, json_int_t *id)
{
    bool unsigned_ = in_range(uv, count, 0.0f);
    double steps = (double)((1u << bits_or(w->gltf->uv_bits, 12)) - 1), full = unsigned_ ? 65535.0 : 32767.0;
    uint16_t *q = geo_alloc_array(w->a, (uint64_t)count * 2 + 1, sizeof *q);
    if (!q)
        return geo_fail_oom();
    for (size_t i = 0; i < (size_t)count * 2; i++) {
        long v = lround(round((double)uv[i] * steps) / steps * full);
        q[i] = unsigned_ ? (uint16_t)v : (uint16_t)(int16_t)v;
    }
    geo_status s = add_quantized(w, q, count, 4, unsigned_ ? GEO_GLTF_UNSIGNED_SHORT : GEO_GLTF_SHORT, true, "VEC2",
                                 NULL, NULL, NULL, id);
    geo_free_array(w->a, q, (uint64_t)count * 2 + 1, sizeof *q);
    return s;
}

/* The vertices of a primitive's mesh as accessors. */
static geo_status add_vertices(writer *w, const geo_mesh *m, vertex_ids *ids)
{
    const geo_write_options *o = w->options;
    ids->position = ids->normal = ids->uv = ids->color = -1;
    bool quantize = w->gltf->quantize;
    geo_status s = w->grid && w->grid->on
                       ? add_quantized_positions(w, m, &ids->position)
                       : add_attribute(w, m->positions, m->vertex_count, 3, "VEC3", true, &ids->position);
    if (!s && m->normals && !o->no_normals) {
        float *fixed;
        size_t changed, zero;
        s = unit_normals(m, &fixed, &changed, &zero);
        if (!s && quantize)
            s = add_quantized_normals(w, fixed ? fixed : m->normals, m->vertex_count, &ids->normal);
        else if (!s)
            s = add_attribute(w, fixed ? fixed : m->normals, m->vertex_count, 3, "VEC3", false, &ids->normal);
        if (fixed) {
            char message[256];
            snprintf(message, sizeof message,
                     "%zu normals not of unit length (glTF requires unit normals) were normalized, "
                     "%zu of them zero or not finite written as +Z",
                     changed, zero);
            warn(w, message);
            geo_free_array(m->allocator, fixed, (uint64_t)m->vertex_count * 3, sizeof *fixed);
        }
    }
    /* UVs outside [-1, 1] stay float: a normalized grid cannot hold them */
    if (!s && m->uvs && !o->no_uvs && quantize && in_range(m->uvs, m->vertex_count, -1.0f))
        s = add_quantized_uvs(w, m->uvs, m->vertex_count, &ids->uv);
    else if (!s && m->uvs && !o->no_uvs)
        s = add_attribute(w, m->uvs, m->vertex_count, 2, "VEC2", false, &ids->uv);
    if (!s && m->colors && !o->no_colors)
        s = add_attribute(w, m->colors, m->vertex_count, 4, "VEC4", false, &ids->color);
    return s;
}

/* Whether two meshes hold the same vertices (the arrays the writer writes). */
static bool same_array(const float *a, const float *b, size_t n)
{
    return a == b || (a && b && memcmp(a, b, n * sizeof *a) == 0);
}

static bool same_vertices(const geo_mesh *a, const geo_mesh *b)
{
    if (a->vertex_count != b->vertex_count || !a->normals != !b->normals || !a->uvs != !b->uvs ||
        !a->colors != !b->colors)
        return false;
    size_t n = a->vertex_count;
    return same_array(a->positions, b->positions, n * 3) && same_array(a->normals, b->normals, n * 3) &&
           same_array(a->uvs, b->uvs, n * 2) && same_array(a->colors, b->colors, n * 4);
}

/* One glTF primitive of `count` indices in `mode`. */
static geo_status add_primitive(writer *w, json_t *primitives, const vertex_ids *ids, const uint32_t *indices,
                                size_t count, int mode, int32_t material, json_t *extra)
{
    if (!count)
        return GEO_OK;
    json_int_t view = 0, accessor = 0;
    geo_status s = put_view(w, indices, count, sizeof *indices,
                            mode == GEO_PRIMITIVE_TRIANGLES ? GEO_GLTF_MESHOPT_TRIANGLES : GEO_GLTF_MESHOPT_INDICES,
                            false, NULL, &view);
    if (!s)
        s = add_accessor(w, view, GEO_GLTF_UNSIGNED_INT, count, "SCALAR", NULL, NULL, &accessor);
    if (s)
        return s;
    json_t *attributes = json_pack("{s:I}", "POSITION", ids->position);
    if (!attributes)
        return geo_fail_oom();
    if (ids->normal >= 0)
        json_object_set_new(attributes, "NORMAL", json_integer(ids->normal));
    if (ids->uv >= 0)
        json_object_set_new(attributes, "TEXCOORD_0", json_integer(ids->uv));
    if (ids->color >= 0)
        json_object_set_new(attributes, "COLOR_0", json_integer(ids->color));
    if (extra) { /* JOINTS_n / WEIGHTS_n kept verbatim */
        const char *key;
        json_t *value;
        json_object_foreach(json_object_get(extra, "attributes"), key, value)
        {
            if (json_object_set(attributes, key, value)) {
                json_decref(attributes);
                return geo_fail_oom();
            }
        }
    }
    json_t *p = json_pack("{s:o,s:I,s:i}", "attributes", attributes, "indices", accessor, "mode", mode);
    if (!p)
        return geo_fail_oom();
    if (material >= 0 && (uint32_t)material < w->scene->material_count && !w->options->no_materials)
        json_object_set_new(p, "material", json_integer(material));
    if (extra && json_object_get(extra, "targets"))
        json_object_set(p, "targets", json_object_get(extra, "targets"));
    return json_push(primitives, p);
}

/* A scene primitive's elements: its faces fan-triangulated (§4.13) as
 * TRIANGLES; its polylines as the LINE_STRIP or LINE_LOOP they were read
 * from when there is one, else as LINES; its points as POINTS. */
static geo_status add_elements(writer *w, json_t *primitives, const geo_scene_primitive *p, const vertex_ids *ids,
                               json_t *extra)
{
    const geo_mesh *m = p->mesh;
    const geo_allocator *a = m->allocator;
    uint64_t total = geo_mesh_triangle_count(m) * 3;
    geo_status s = GEO_OK;
    if (total) {
        uint32_t *idx = geo_alloc_array(a, total, sizeof *idx);
        if (!idx)
            return geo_fail_oom();
        size_t n = 0;
        for (uint32_t f = 0; f < m->face_count; f++) {
            const uint32_t *c = geo_mesh_face(m, f);
            for (uint32_t k = 1; k + 1 < geo_mesh_face_size(m, f); k++) {
                idx[n++] = c[0];
                idx[n++] = c[k];
                idx[n++] = c[k + 1];
            }
        }
        s = add_primitive(w, primitives, ids, idx, n, GEO_PRIMITIVE_TRIANGLES, p->material, extra);
        geo_free_array(a, idx, total, sizeof *idx);
    }
    if (!s && m->line_count) {
        const uint32_t *li = m->line_indices, *lo = m->line_offsets;
        uint32_t first = lo[0], length = lo[1] - lo[0];
        if (m->line_count == 1 && p->mode == GEO_PRIMITIVE_LINE_STRIP) {
            s = add_primitive(w, primitives, ids, li + first, length, GEO_PRIMITIVE_LINE_STRIP, p->material, extra);
        } else if (m->line_count == 1 && p->mode == GEO_PRIMITIVE_LINE_LOOP && length > 2 &&
                   li[first] == li[first + length - 1]) {
            s = add_primitive(w, primitives, ids, li + first, length - 1, GEO_PRIMITIVE_LINE_LOOP, p->material,
                              extra);
        } else {
            uint64_t segments = 0;
            for (uint32_t l = 0; l < m->line_count; l++)
                segments += lo[l + 1] - lo[l] - 1;
            uint32_t *idx = geo_alloc_array(a, segments * 2, sizeof *idx);
            if (!idx)
                return geo_fail_oom();
            size_t n = 0;
            for (uint32_t l = 0; l < m->line_count; l++)
                for (uint32_t k = lo[l]; k + 1 < lo[l + 1]; k++) {
                    idx[n++] = li[k];
                    idx[n++] = li[k + 1];
                }
            s = add_primitive(w, primitives, ids, idx, n, GEO_PRIMITIVE_LINES, p->material, extra);
            geo_free_array(a, idx, segments * 2, sizeof *idx);
        }
    }
    if (!s && m->point_count)
        s = add_primitive(w, primitives, ids, m->point_indices, m->point_count, GEO_PRIMITIVE_POINTS, p->material,
                          extra);
    return s;
}

/* The accessors kept verbatim, first: their indices are the ones the kept
 * JSON uses. */
static geo_status add_extra_accessors(writer *w)
{
    const struct geo_scene_extras *x = w->extras;
    geo_status s = GEO_OK;
    for (uint32_t i = 0; i < x->accessor_count && !s; i++) {
        const geo_extras_accessor *a = &x->accessors[i];
        size_t offset = w->bin.size;
        json_int_t view = 0;
        s = bb_append(&w->bin, a->data, a->size);
        if (!s)
            s = add_view(w, offset, a->size, a->vertex ? TARGET_ARRAY_BUFFER : 0, &view);
        if (!s && a->stride)
            s = json_put(json_array_get(w->views, (size_t)view), "byteStride", json_integer(a->stride));
        json_t *o = s ? NULL : json_deep_copy(a->json);
        if (!s)
            s = json_put(o, "bufferView", json_integer(view)); /* NULL o: json_put reports it */
        if (!s)
            s = json_push(w->accessors, json_incref(o));
        json_decref(o);
    }
    return s;
}

/* A Draco accessor: no bufferView, the data is in the extension's
 * bitstream (KHR_draco_mesh_compression). */
static geo_status add_draco_accessor(writer *w, int type, size_t count, const char *kind, json_t *min, json_t *max,
                                     json_int_t *id)
{
    geo_status s = add_accessor(w, 0, type, count, kind, min, max, id);
    if (!s)
        json_object_del(json_array_get(w->accessors, (size_t)*id), "bufferView");
    return s;
}

/* A primitive's triangles as one KHR_draco_mesh_compression bitstream
 * (geo_draco_encode). The stream is decoded again: its vertex count (Draco
 * merges equal vertices) and quantised positions give the accessors' count
 * and POSITION's min / max, and a stream that does not decode is never
 * written. Attribute ids are the shim's order: position, texcoord, normal. */
static geo_status add_draco_primitive(writer *w, json_t *primitives, const geo_scene_primitive *p)
{
    const geo_write_options *o = w->options;
    geo_mesh tri = *p->mesh;
    tri.line_count = tri.point_count = 0;
    if (tri.colors && !o->no_colors && !w->warned_colors) {
        warn(w, "colours are left out of Draco-compressed primitives");
        w->warned_colors = true;
    }
    geo_draco_options d = geo_draco_options_default();
    d.position_bits = w->gltf->position_bits;
    d.normal_bits = w->gltf->normal_bits;
    d.uv_bits = w->gltf->uv_bits;
    d.no_normals = o->no_normals;
    d.no_uvs = o->no_uvs;
    void *data = NULL;
    size_t size = 0;
    geo_mesh *dec = NULL;
    geo_status s = geo_draco_encode(&tri, &d, &data, &size, NULL);
    if (!s) {
        geo_read_options ro = geo_read_options_default();
        ro.allocator = w->a;
        s = geo_draco_decode(data, size, "KHR_draco_mesh_compression", &ro, &dec);
    }
    size_t offset = w->bin.size;
    json_int_t view = 0, pos = -1, nrm = -1, uv = -1, idx = -1;
    if (!s)
        s = bb_append(&w->bin, data, size);
    geo_draco_free(data);
    if (!s)
        s = add_view(w, offset, size, 0, &view);
    if (!s) {
        float lo[3], hi[3];
        for (int k = 0; k < 3; k++)
            lo[k] = hi[k] = dec->vertex_count ? dec->positions[k] : 0.0f;
        for (size_t i = 0; i < dec->vertex_count; i++)
            for (int k = 0; k < 3; k++) {
                float x = dec->positions[i * 3 + k];
                lo[k] = x < lo[k] ? x : lo[k];
                hi[k] = x > hi[k] ? x : hi[k];
            }
        json_t *min = json_pack("[f,f,f]", (double)lo[0], (double)lo[1], (double)lo[2]);
        json_t *max = json_pack("[f,f,f]", (double)hi[0], (double)hi[1], (double)hi[2]);
        s = min && max ? add_draco_accessor(w, GEO_GLTF_FLOAT, dec->vertex_count, "VEC3", min, max, &pos)
                       : (json_decref(min), json_decref(max), geo_fail_oom());
    }
    if (!s && dec->normals)
        s = add_draco_accessor(w, GEO_GLTF_FLOAT, dec->vertex_count, "VEC3", NULL, NULL, &nrm);
    if (!s && dec->uvs)
        s = add_draco_accessor(w, GEO_GLTF_FLOAT, dec->vertex_count, "VEC2", NULL, NULL, &uv);
    if (!s)
        s = add_draco_accessor(w, GEO_GLTF_UNSIGNED_INT, (size_t)geo_mesh_triangle_count(dec) * 3, "SCALAR", NULL,
                               NULL, &idx);
    json_t *attributes = NULL, *ids = NULL, *prim = NULL;
    if (!s) {
        attributes = json_pack("{s:I}", "POSITION", pos);
        ids = json_pack("{s:i}", "POSITION", 0);
        s = attributes && ids ? GEO_OK : geo_fail_oom();
    }
    int next = 1;
    if (!s && uv >= 0) {
        s = json_put(attributes, "TEXCOORD_0", json_integer(uv));
        if (!s)
            s = json_put(ids, "TEXCOORD_0", json_integer(next++));
    }
    if (!s && nrm >= 0) {
        s = json_put(attributes, "NORMAL", json_integer(nrm));
        if (!s)
            s = json_put(ids, "NORMAL", json_integer(next++));
    }
    if (!s) {
        prim = json_pack("{s:O,s:I,s:i,s:{s:{s:I,s:O}}}", "attributes", attributes, "indices", idx, "mode",
                         GEO_PRIMITIVE_TRIANGLES, "extensions", "KHR_draco_mesh_compression", "bufferView", view,
                         "attributes", ids);
        s = prim ? GEO_OK : geo_fail_oom();
    }
    if (!s && p->material >= 0 && (uint32_t)p->material < w->scene->material_count && !o->no_materials)
        s = json_put(prim, "material", json_integer(p->material));
    json_decref(attributes);
    json_decref(ids);
    if (dec)
        geo_mesh_destroy(dec);
    if (s) {
        json_decref(prim);
        return s;
    }
    w->used_draco = true;
    return json_push(primitives, prim);
}

/* The quantisation grid of a mesh's positions: the bounding box of every
 * primitive's vertices, its largest extent in 2^bits - 1 steps. */
static void mesh_grid_for(const writer *w, const geo_scene_mesh *mesh, mesh_grid *g)
{
    memset(g, 0, sizeof *g);
    int bits = bits_or(w->gltf->position_bits, 14);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t p = 0; p < mesh->primitive_count; p++) {
        const geo_mesh *m = mesh->primitives[p].mesh;
        for (size_t i = 0; m && i < m->vertex_count; i++)
            for (int k = 0; k < 3; k++) {
                double x = m->positions[i * 3 + k];
                lo[k] = x < lo[k] ? x : lo[k];
                hi[k] = x > hi[k] ? x : hi[k];
            }
    }
    if (!(lo[0] <= hi[0]))
        return;
    double extent = 0;
    for (int k = 0; k < 3; k++)
        extent = hi[k] - lo[k] > extent ? hi[k] - lo[k] : extent;
    g->on = true;
    g->steps = (1u << bits) - 1;
    g->scale = extent > 0 ? (float)(extent / g->steps) : 1.0f;
    for (int k = 0; k < 3; k++)
        g->offset[k] = (float)lo[k];
}

/* Every mesh of the scene; a mesh left with no primitive (no elements) is
 * left out and mesh_map says so (-1), so no node refers to it. */
static geo_status add_meshes(writer *w, json_t *meshes, int32_t *mesh_map)
{
    const geo_scene *sc = w->scene;
    geo_status s = GEO_OK;
    for (uint32_t i = 0; i < sc->mesh_count && !s; i++) {
        const geo_scene_mesh *mesh = &sc->meshes[i];
        mesh_map[i] = -1;
        vertex_ids *ids = geo_alloc_array(w->a, mesh->primitive_count ? mesh->primitive_count : 1, sizeof *ids);
        json_t *primitives = json_array();
        if (!ids || !primitives) {
            json_decref(primitives);
            geo_free_array(w->a, ids, mesh->primitive_count ? mesh->primitive_count : 1, sizeof *ids);
            return geo_fail_oom();
        }
        /* skins and morph targets keep float positions: a skinned mesh
         * ignores its node's transform, where the grid would go */
        w->grid = NULL;
        if (w->gltf->quantize && w->gltf->compression != GEO_GLTF_COMPRESS_DRACO &&
            !(w->extras && w->extras->any)) {
            mesh_grid_for(w, mesh, &w->grids[i]);
            w->grid = &w->grids[i];
        }
        bool draco = w->gltf->compression == GEO_GLTF_COMPRESS_DRACO;
        for (uint32_t p = 0; p < mesh->primitive_count && !s; p++) {
            const geo_scene_primitive *pr = &mesh->primitives[p];
            ids[p].position = -1;
            if (!pr->mesh || !pr->mesh->vertex_count)
                continue;
            json_t *kept = geo_scene_extras_primitive(w->extras, i, p);
            if (draco && !kept && geo_mesh_triangle_count(pr->mesh)) {
                /* the triangles as Draco; lines and points stay as accessors of their own */
                s = add_draco_primitive(w, primitives, pr);
                if (s || (!pr->mesh->line_count && !pr->mesh->point_count))
                    continue;
                geo_mesh rest = *pr->mesh;
                rest.face_count = 0;
                geo_scene_primitive rp = *pr;
                rp.mesh = &rest;
                s = add_vertices(w, &rest, &ids[p]);
                if (!s)
                    s = add_elements(w, primitives, &rp, &ids[p], NULL);
                ids[p].position = -1; /* its vertices are not the other primitives' */
                continue;
            }
            int32_t q = pr->vertex_source;
            if (q >= 0 && (uint32_t)q < p && ids[q].position >= 0 && same_vertices(mesh->primitives[q].mesh, pr->mesh))
                ids[p] = ids[q];
            else if (geo_mesh_triangle_count(pr->mesh) || pr->mesh->line_count || pr->mesh->point_count)
                s = add_vertices(w, pr->mesh, &ids[p]);
            if (!s && ids[p].position >= 0)
                s = add_elements(w, primitives, pr, &ids[p], geo_scene_extras_primitive(w->extras, i, p));
        }
        geo_free_array(w->a, ids, mesh->primitive_count ? mesh->primitive_count : 1, sizeof *ids);
        if (!s && json_array_size(primitives)) {
            json_t *o = json_pack("{s:O}", "primitives", primitives);
            if (o && mesh->name)
                s = json_put(o, "name", json_string(mesh->name));
            json_t *weights = w->extras ? json_object_get(json_array_get(w->extras->meshes, i), "weights") : NULL;
            if (!s && o && weights)
                s = json_put(o, "weights", json_incref(weights));
            mesh_map[i] = (int32_t)json_array_size(meshes);
            s = s ? s : json_push(meshes, o);
        }
        json_decref(primitives);
    }
    return s;
}

static bool is_identity_trs(const geo_scene_node *n, int which)
{
    switch (which) {
    case 0: return n->translation[0] == 0 && n->translation[1] == 0 && n->translation[2] == 0;
    case 1: return n->rotation[0] == 0 && n->rotation[1] == 0 && n->rotation[2] == 0 && n->rotation[3] == 1;
    default: return n->scale[0] == 1 && n->scale[1] == 1 && n->scale[2] == 1;
    }
}

static json_t *float_array(const float *v, size_t n)
{
    json_t *a = json_array();
    for (size_t i = 0; a && i < n; i++)
        if (json_array_append_new(a, json_real((double)v[i]))) {
            json_decref(a);
            return NULL;
        }
    return a;
}

static json_t *index_array(const uint32_t *v, uint32_t n)
{
    json_t *a = json_array();
    for (uint32_t i = 0; a && i < n; i++)
        if (json_array_append_new(a, json_integer(v[i]))) {
            json_decref(a);
            return NULL;
        }
    return a;
}

/* A node of a mesh with quantised positions holds the mesh through a
 * child node (appended after the scene's nodes, so every kept index holds)
 * whose transform is the grid's: translation offset, uniform scale. */
static geo_status add_grid_node(writer *w, json_t *nodes, json_t *o, const geo_scene_node *n, int32_t mesh)
{
    const mesh_grid *g = &w->grids[n->mesh];
    json_t *children = n->child_count ? index_array(n->children, n->child_count) : json_array();
    json_int_t at = (json_int_t)(w->scene->node_count + w->grid_nodes);
    json_t *child = json_pack("{s:i,s:[f,f,f],s:[f,f,f]}", "mesh", mesh, "translation", (double)g->offset[0],
                              (double)g->offset[1], (double)g->offset[2], "scale", (double)g->scale,
                              (double)g->scale, (double)g->scale);
    geo_status s = children && child && !json_array_append_new(children, json_integer(at)) ? GEO_OK : geo_fail_oom();
    if (!s)
        s = json_put(o, "children", json_incref(children));
    if (!s)
        s = json_push(w->grid_children, json_incref(child));
    json_decref(children);
    json_decref(child);
    (void)nodes;
    w->grid_nodes++;
    return s;
}

static geo_status add_nodes(writer *w, json_t *nodes, const int32_t *mesh_map)
{
    const geo_scene *sc = w->scene;
    geo_status s = w->grid_children ? GEO_OK : geo_fail_oom();
    for (uint32_t i = 0; i < sc->node_count && !s; i++) {
        const geo_scene_node *n = &sc->nodes[i];
        json_t *o = json_object();
        s = o ? GEO_OK : geo_fail_oom();
        if (!s && n->name)
            s = json_put(o, "name", json_string(n->name));
        bool has_mesh = n->mesh >= 0 && (uint32_t)n->mesh < sc->mesh_count && mesh_map[n->mesh] >= 0;
        if (!s && has_mesh && w->grids[n->mesh].on) {
            s = add_grid_node(w, nodes, o, n, mesh_map[n->mesh]);
        } else {
            if (!s && has_mesh)
                s = json_put(o, "mesh", json_integer(mesh_map[n->mesh]));
            if (!s && n->child_count)
                s = json_put(o, "children", index_array(n->children, n->child_count));
        }
        json_t *kept = w->extras ? json_array_get(w->extras->nodes, i) : NULL;
        if (!s && json_object_get(kept, "skin"))
            s = json_put(o, "skin", json_incref(json_object_get(kept, "skin")));
        if (!s && json_object_get(kept, "weights"))
            s = json_put(o, "weights", json_incref(json_object_get(kept, "weights")));
        if (!s && n->has_matrix) {
            s = json_put(o, "matrix", float_array(n->matrix, 16));
        } else {
            if (!s && !is_identity_trs(n, 0))
                s = json_put(o, "translation", float_array(n->translation, 3));
            if (!s && !is_identity_trs(n, 1))
                s = json_put(o, "rotation", float_array(n->rotation, 4));
            if (!s && !is_identity_trs(n, 2))
                s = json_put(o, "scale", float_array(n->scale, 3));
        }
        s = s ? (json_decref(o), s) : json_push(nodes, o);
    }
    for (size_t i = 0; i < json_array_size(w->grid_children) && !s; i++)
        s = json_push(nodes, json_incref(json_array_get(w->grid_children, i)));
    return s;
}

static geo_status add_scenes(writer *w, json_t *scenes)
{
    const geo_scene *sc = w->scene;
    geo_status s = GEO_OK;
    for (uint32_t i = 0; i < sc->scene_count && !s; i++) {
        const geo_scene_root *r = &sc->scenes[i];
        json_t *o = json_object();
        s = o ? GEO_OK : geo_fail_oom();
        if (!s && r->node_count) /* scene.nodes has at least one item when present */
            s = json_put(o, "nodes", index_array(r->nodes, r->node_count));
        if (!s && r->name)
            s = json_put(o, "name", json_string(r->name));
        s = s ? (json_decref(o), s) : json_push(scenes, o);
    }
    return s;
}

const char *geo_gltf_image_mime(const unsigned char *b, size_t n)
{
    if (n >= 8 && memcmp(b, "\x89PNG\r\n\x1a\n", 8) == 0)
        return "image/png";
    if (n >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF)
        return "image/jpeg";
    return NULL;
}

static geo_status base64_data_uri(const geo_allocator *a, const char *mime, const unsigned char *data, size_t n,
                                  json_t **out)
{
    static const char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    size_t head = strlen(mime) + 13, len = head + (n + 2) / 3 * 4 + 1;
    char *text = geo_alloc(a, len);
    if (!text)
        return geo_fail_oom();
    size_t o = (size_t)sprintf(text, "data:%s;base64,", mime);
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)data[i] << 16 | (i + 1 < n ? (uint32_t)data[i + 1] << 8 : 0) |
                     (i + 2 < n ? data[i + 2] : 0);
        text[o++] = alphabet[v >> 18 & 63];
        text[o++] = alphabet[v >> 12 & 63];
        text[o++] = i + 1 < n ? alphabet[v >> 6 & 63] : '=';
        text[o++] = i + 2 < n ? alphabet[v & 63] : '=';
    }
    text[o] = '\0';
    *out = json_string(text);
    geo_free(a, text, len);
    return *out ? GEO_OK : geo_fail_oom();
}

/* Images: bytes as buffer views (a .glb, or a .gltf file whose caller left
 * them in memory) or data URIs (a .gltf on stdout), files by their URI. An
 * image with no bytes and no URI, or bytes that are neither PNG nor JPEG
 * and come without a MIME type, is left out (with a warning) and so are the
 * textures that use it. */
static geo_status add_images(writer *w, json_t *images)
{
    const geo_scene *sc = w->scene;
    geo_status s = GEO_OK;
    for (uint32_t i = 0; i < sc->image_count && !s; i++) {
        const geo_scene_image *im = &sc->images[i];
        w->image_map[i] = -1;
        json_t *o = json_object();
        if (!o)
            return geo_fail_oom();
        if (im->data) {
            const char *mime = im->mime_type ? im->mime_type : geo_gltf_image_mime(im->data, im->size);
            if (!mime) {
                char message[512];
                snprintf(message, sizeof message, "texture %s is neither PNG nor JPEG: left out of the %s",
                         im->name ? im->name : im->uri ? im->uri : "(unnamed image)", w->glb ? ".glb" : ".gltf");
                warn(w, message);
                json_decref(o);
                continue;
            }
            if (w->to_stdout && !w->glb) {
                json_t *uri;
                s = base64_data_uri(w->a, mime, im->data, im->size, &uri);
                if (!s)
                    s = json_put(o, "uri", uri);
            } else {
                size_t offset = w->bin.size;
                json_int_t view = 0;
                s = bb_append(&w->bin, im->data, im->size);
                if (!s)
                    s = add_view(w, offset, im->size, 0, &view);
                if (!s)
                    s = json_put(o, "bufferView", json_integer(view));
            }
            if (!s)
                s = json_put(o, "mimeType", json_string(mime));
        } else if (im->uri) {
            /* json_string refuses a URI that is not UTF-8: such an image is left out */
            json_t *uri = json_string(im->uri);
            if (!uri) {
                json_decref(o);
                continue;
            }
            s = json_put(o, "uri", uri);
            if (!s && im->mime_type)
                s = json_put(o, "mimeType", json_string(im->mime_type));
        } else {
            json_decref(o);
            continue;
        }
        if (!s && im->name)
            s = json_put(o, "name", json_string(im->name));
        if (s) {
            json_decref(o);
            break;
        }
        w->image_map[i] = (int32_t)json_array_size(images);
        s = json_push(images, o);
    }
    return s;
}

static geo_status add_samplers(writer *w, json_t *samplers)
{
    const geo_scene *sc = w->scene;
    geo_status s = GEO_OK;
    for (uint32_t i = 0; i < sc->sampler_count && !s; i++) {
        const geo_scene_sampler *sm = &sc->samplers[i];
        json_t *o = json_object();
        s = o ? GEO_OK : geo_fail_oom();
        if (!s && sm->mag_filter >= 0)
            s = json_put(o, "magFilter", json_integer(sm->mag_filter));
        if (!s && sm->min_filter >= 0)
            s = json_put(o, "minFilter", json_integer(sm->min_filter));
        if (!s && sm->wrap_s >= 0 && sm->wrap_s != 10497)
            s = json_put(o, "wrapS", json_integer(sm->wrap_s));
        if (!s && sm->wrap_t >= 0 && sm->wrap_t != 10497)
            s = json_put(o, "wrapT", json_integer(sm->wrap_t));
        if (!s && sm->name)
            s = json_put(o, "name", json_string(sm->name));
        s = s ? (json_decref(o), s) : json_push(samplers, o);
    }
    return s;
}

/* A texture whose image was left out is left out too (a texture with no
 * source at all stays: the spec allows it). */
static geo_status add_textures(writer *w, json_t *textures)
{
    const geo_scene *sc = w->scene;
    geo_status s = GEO_OK;
    for (uint32_t i = 0; i < sc->texture_count && !s; i++) {
        const geo_scene_texture *t = &sc->textures[i];
        w->texture_map[i] = -1;
        int32_t image = t->image >= 0 && (uint32_t)t->image < sc->image_count ? w->image_map[t->image] : -1;
        if (t->image >= 0 && image < 0)
            continue;
        json_t *o = json_object();
        s = o ? GEO_OK : geo_fail_oom();
        if (!s && image >= 0)
            s = json_put(o, "source", json_integer(image));
        if (!s && t->sampler >= 0 && (uint32_t)t->sampler < sc->sampler_count)
            s = json_put(o, "sampler", json_integer(t->sampler));
        if (!s && t->name)
            s = json_put(o, "name", json_string(t->name));
        if (s) {
            json_decref(o);
            break;
        }
        w->texture_map[i] = (int32_t)json_array_size(textures);
        s = json_push(textures, o);
    }
    return s;
}

/* A textureInfo (§3.9.2): index, texCoord, the normal texture's scale or
 * the occlusion texture's strength (`scale_key`), KHR_texture_transform. */
static geo_status add_texture_ref(writer *w, json_t *obj, const char *key, const geo_texture_ref *t,
                                  const char *scale_key, const char *material)
{
    const geo_scene *sc = w->scene;
    if (t->texture < 0 || (uint32_t)t->texture >= sc->texture_count || w->texture_map[t->texture] < 0)
        return GEO_OK;
    json_t *o = json_pack("{s:i}", "index", w->texture_map[t->texture]);
    geo_status s = o ? GEO_OK : geo_fail_oom();
    if (!s && t->texcoord) {
        /* the scene holds TEXCOORD_0 only: a binding to another set would
         * name an attribute the primitives do not have */
        char message[256];
        snprintf(message, sizeof message, "%s of material %s used TEXCOORD_%u, which is not kept: it uses TEXCOORD_0",
                 key, material, t->texcoord);
        warn(w, message);
    }
    if (!s && scale_key && t->scale != 1.0f)
        s = json_put(o, scale_key, json_real((double)t->scale));
    if (!s && t->has_transform) {
        json_t *x = json_pack("{s:[f,f],s:f,s:[f,f]}", "offset", (double)t->offset[0], (double)t->offset[1],
                              "rotation", (double)t->rotation, "scale", (double)t->uv_scale[0],
                              (double)t->uv_scale[1]);
        s = json_put(o, "extensions", x ? json_pack("{s:o}", "KHR_texture_transform", x) : NULL);
        w->used_transform = true;
    }
    if (s) {
        json_decref(o);
        return s;
    }
    return json_put(obj, key, o);
}

static geo_status add_materials(writer *w, json_t *materials)
{
    const geo_scene *sc = w->scene;
    geo_status s = GEO_OK;
    for (uint32_t i = 0; i < sc->material_count && !s; i++) {
        const geo_scene_material *m = &sc->materials[i];
        json_t *pbr = json_pack("{s:[f,f,f,f],s:f,s:f}", "baseColorFactor", (double)m->base_color[0],
                                (double)m->base_color[1], (double)m->base_color[2], (double)m->base_color[3],
                                "metallicFactor", (double)m->metallic, "roughnessFactor", (double)m->roughness);
        json_t *o = pbr ? json_pack("{s:o}", "pbrMetallicRoughness", pbr) : NULL;
        if (!o)
            return geo_fail_oom();
        char label[160];
        snprintf(label, sizeof label, "%u%s%.120s", i, m->name ? " " : "", m->name ? m->name : "");
        s = add_texture_ref(w, pbr, "baseColorTexture", &m->base_color_texture, NULL, label);
        if (!s)
            s = add_texture_ref(w, pbr, "metallicRoughnessTexture", &m->metallic_roughness_texture, NULL, label);
        if (!s && m->name)
            s = json_put(o, "name", json_string(m->name));
        if (!s && (m->emissive[0] || m->emissive[1] || m->emissive[2]))
            s = json_put(o, "emissiveFactor", float_array(m->emissive, 3));
        if (!s && m->alpha_mode != GEO_ALPHA_OPAQUE)
            s = json_put(o, "alphaMode", json_string(geo_alpha_mode_name(m->alpha_mode)));
        if (!s && m->alpha_mode == GEO_ALPHA_MASK && m->alpha_cutoff != 0.5f)
            s = json_put(o, "alphaCutoff", json_real((double)m->alpha_cutoff));
        if (!s && m->double_sided)
            s = json_put(o, "doubleSided", json_true());
        if (!s)
            s = add_texture_ref(w, o, "normalTexture", &m->normal_texture, "scale", label);
        if (!s)
            s = add_texture_ref(w, o, "occlusionTexture", &m->occlusion_texture, "strength", label);
        if (!s)
            s = add_texture_ref(w, o, "emissiveTexture", &m->emissive_texture, NULL, label);
        if (!s && m->unlit) {
            s = json_put(o, "extensions", json_pack("{s:{}}", "KHR_materials_unlit"));
            w->used_unlit = true;
        }
        s = s ? (json_decref(o), s) : json_push(materials, o);
    }
    return s;
}

static void percent_encode(const char *in, char *out, size_t size)
{
    static const char hex[] = "0123456789ABCDEF";
    size_t o = 0;
    for (const unsigned char *p = (const unsigned char *)in; *p && o + 4 < size; p++) {
        if ((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') || strchr("-._~", *p))
            out[o++] = (char)*p;
        else {
            out[o++] = '%';
            out[o++] = hex[*p >> 4];
            out[o++] = hex[*p & 15];
        }
    }
    out[o] = '\0';
}

static geo_status write_all(FILE *out, const char *name, const void *data, size_t n)
{
    if (n && fwrite(data, 1, n, out) != n)
        return geo_fail(GEO_ERR_IO, "%s: write failed: %s", name, strerror(errno));
    return GEO_OK;
}

static void put32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)v, p[1] = (unsigned char)(v >> 8), p[2] = (unsigned char)(v >> 16),
    p[3] = (unsigned char)(v >> 24);
}

static geo_status write_glb(FILE *out, const char *name, const char *json, const byte_buffer *bin)
{
    size_t jl = strlen(json), jpad = (4 - jl % 4) % 4;
    uint64_t total = 12 + 8 + (uint64_t)jl + jpad + (bin->size ? 8 + (uint64_t)bin->size : 0);
    if (total > UINT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "%s: %llu bytes do not fit a GLB (4 GiB at most)", name,
                        (unsigned long long)total);
    unsigned char head[20];
    memcpy(head, "glTF", 4);
    put32(head + 4, 2);
    put32(head + 8, (uint32_t)total);
    put32(head + 12, (uint32_t)(jl + jpad));
    memcpy(head + 16, "JSON", 4);
    geo_status s = write_all(out, name, head, 20);
    if (!s)
        s = write_all(out, name, json, jl);
    if (!s)
        s = write_all(out, name, "   ", jpad); /* the JSON chunk pads with spaces */
    if (!s && bin->size) {
        put32(head, (uint32_t)bin->size); /* bin->size is a multiple of 4 already */
        memcpy(head + 4, "BIN\0", 4);
        s = write_all(out, name, head, 8);
        if (!s)
            s = write_all(out, name, bin->data, bin->size);
    }
    return s;
}

/* "<dir>/<stem>.bin" for path, and its base name into `uri` (encoded). */
static geo_status bin_path_for(const char *path, char *bin, size_t size, char *uri, size_t uri_size)
{
    const char *slash = strrchr(path, '/'), *dot = strrchr(path, '.');
    size_t stem = dot && (!slash || dot > slash) ? (size_t)(dot - path) : strlen(path);
    if (stem + 5 > size)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: path too long", path);
    memcpy(bin, path, stem);
    memcpy(bin + stem, ".bin", 5);
    const char *base = strrchr(bin, '/');
    percent_encode(base ? base + 1 : bin, uri, uri_size);
    return GEO_OK;
}

/* The root object's members in glTF's customary order (the output is the
 * same bytes for the same scene). */
static geo_status build_root(writer *w, json_t *root)
{
    const geo_scene *sc = w->scene;
    json_t *materials = json_array(), *images = json_array(), *textures = json_array(), *samplers = json_array(),
           *meshes = json_array(), *nodes = json_array(), *scenes = json_array();
    int32_t *mesh_map = geo_alloc_array(w->a, sc->mesh_count + 1, sizeof *mesh_map);
    w->image_map = geo_alloc_array(w->a, sc->image_count + 1, sizeof *w->image_map);
    w->texture_map = geo_alloc_array(w->a, sc->texture_count + 1, sizeof *w->texture_map);
    w->grids = geo_alloc_zeroed(w->a, geo_array_bytes((uint64_t)sc->mesh_count + 1, sizeof *w->grids));
    w->grid_children = json_array();
    geo_status s = materials && images && textures && samplers && meshes && nodes && scenes && mesh_map &&
                           w->image_map && w->texture_map && w->grids
                       ? GEO_OK
                       : geo_fail_oom();
    /* geometry first in the buffer (what is kept verbatim before it), images after it */
    if (!s && w->extras)
        s = add_extra_accessors(w);
    if (!s)
        s = add_meshes(w, meshes, mesh_map);
    if (!s)
        s = add_nodes(w, nodes, mesh_map);
    if (!s)
        s = add_scenes(w, scenes);
    bool with_materials = !w->options->no_materials;
    if (!s && with_materials)
        s = add_images(w, images);
    if (!s && with_materials)
        s = add_samplers(w, samplers);
    if (!s && with_materials)
        s = add_textures(w, textures);
    if (!s && with_materials)
        s = add_materials(w, materials);
    struct {
        const char *key;
        json_t *value;
    } order[] = {{"materials", materials}, {"images", images},   {"textures", textures},
                 {"samplers", samplers},   {"meshes", meshes},   {"nodes", nodes}};
    for (size_t i = 0; i < GEO_COUNT_OF(order); i++) {
        if (!s && json_array_size(order[i].value))
            s = json_put(root, order[i].key, json_incref(order[i].value));
        json_decref(order[i].value);
    }
    if (!s && w->bin.size) {
        json_t *buffer = json_pack("{s:I}", "byteLength", (json_int_t)w->bin.size);
        json_t *buffers = buffer ? json_pack("[o]", buffer) : NULL;
        if (buffers && w->used_meshopt) /* the views' uncompressed home: no data, the extension decodes into it */
            json_array_append_new(buffers, json_pack("{s:I,s:{s:{s:b}}}", "byteLength", (json_int_t)w->fallback_size,
                                                     "extensions", "EXT_meshopt_compression", "fallback", 1));
        s = json_put(root, "buffers", buffers);
        if (!s)
            s = json_put(root, "bufferViews", json_incref(w->views));
        if (!s && json_array_size(w->accessors))
            s = json_put(root, "accessors", json_incref(w->accessors));
    }
    if (!s && w->extras && w->extras->animations)
        s = json_put(root, "animations", json_incref(w->extras->animations));
    if (!s && w->extras && w->extras->skins)
        s = json_put(root, "skins", json_incref(w->extras->skins));
    if (!s && json_array_size(scenes))
        s = json_put(root, "scenes", json_incref(scenes));
    json_decref(scenes);
    if (!s && sc->default_scene >= 0 && (uint32_t)sc->default_scene < sc->scene_count)
        s = json_put(root, "scene", json_integer(sc->default_scene));
    if (!s && (w->used_unlit || w->used_transform || w->used_draco || w->used_meshopt || w->used_quantization)) {
        json_t *used = json_array(), *required = json_array();
        if (used && w->used_unlit)
            json_array_append_new(used, json_string("KHR_materials_unlit"));
        if (used && w->used_transform)
            json_array_append_new(used, json_string("KHR_texture_transform"));
        /* the geometry extensions are required: their data is not there without them */
        static const char *const geometry[] = {"KHR_draco_mesh_compression", "EXT_meshopt_compression",
                                               "KHR_mesh_quantization"};
        bool on[] = {w->used_draco, w->used_meshopt, w->used_quantization};
        for (size_t i = 0; i < GEO_COUNT_OF(geometry) && used && required; i++)
            if (on[i]) {
                json_array_append_new(used, json_string(geometry[i]));
                json_array_append_new(required, json_string(geometry[i]));
            }
        s = json_put(root, "extensionsUsed", used);
        if (!s && json_array_size(required))
            s = json_put(root, "extensionsRequired", json_incref(required));
        json_decref(required);
    }
    geo_free_array(w->a, mesh_map, sc->mesh_count + 1, sizeof *mesh_map);
    geo_free(w->a, w->grids, geo_array_bytes((uint64_t)sc->mesh_count + 1, sizeof *w->grids));
    w->grids = NULL;
    json_decref(w->grid_children);
    w->grid_children = NULL;
    return s;
}

geo_gltf_write_options geo_gltf_write_options_default(void)
{
    geo_gltf_write_options o;
    memset(&o, 0, sizeof o);
    return o;
}

geo_status geo_gltf_write_options_check(const geo_gltf_write_options *g)
{
    if (g->compression != GEO_GLTF_COMPRESS_NONE && g->compression != GEO_GLTF_COMPRESS_DRACO &&
        g->compression != GEO_GLTF_COMPRESS_MESHOPT)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "glTF compression %d is none of none, Draco, meshopt",
                        (int)g->compression);
    int hi = g->compression == GEO_GLTF_COMPRESS_DRACO ? 30 : 16;
    const int bits[] = {g->position_bits, g->normal_bits, g->uv_bits};
    for (int i = 0; i < 3; i++)
        if (bits[i] < 0 || bits[i] > hi || (i == 1 && bits[i] == 1))
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s bits %d out of range (%s..%d)",
                            i == 0 ? "position" : i == 1 ? "normal" : "uv", bits[i], i == 1 ? "2" : "1", hi);
    if (g->quantize && g->compression == GEO_GLTF_COMPRESS_DRACO)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "KHR_mesh_quantization does not combine with Draco, which "
                                                  "quantizes itself");
    return GEO_OK;
}

geo_status geo_gltf_write_scene_stream(FILE *out, const char *path, const geo_scene *scene,
                                       const struct geo_scene_extras *extras, const geo_write_options *options,
                                       const geo_gltf_write_options *gltf, bool glb)
{
    const char *name = path ? path : "<stdout>";
    geo_gltf_write_options plain = geo_gltf_write_options_default();
    if (!gltf)
        gltf = &plain;
    geo_status s = geo_gltf_write_options_check(gltf);
    if (s) {
        char why[256];
        snprintf(why, sizeof why, "%s", geo_last_error());
        return geo_fail(s, "%s: %s", name, why);
    }
    writer w;
    memset(&w, 0, sizeof w);
    w.scene = scene;
    w.extras = extras;
    w.options = options;
    w.gltf = gltf;
    w.a = scene->allocator;
    w.bin.a = scene->allocator;
    w.glb = glb;
    w.to_stdout = !path;
    w.views = json_array();
    w.accessors = json_array();
    json_t *root = json_pack("{s:{s:s,s:s}}", "asset", "version", "2.0", "generator", "libgeo");
    s = root && w.views && w.accessors ? GEO_OK : geo_fail_oom();
    if (!s)
        s = build_root(&w, root);
    char bin_path[4096], uri[4096 * 3];
    if (!s && !glb && path && w.bin.size)
        s = bin_path_for(path, bin_path, sizeof bin_path, uri, sizeof uri);
    json_t *buffer = s ? NULL : json_array_get(json_object_get(root, "buffers"), 0);
    if (buffer && !glb && path) {
        s = json_put(buffer, "uri", json_string(uri));
    } else if (buffer && !glb) {
        /* stdout has no side file: the buffer goes into the JSON as a data URI */
        json_t *text;
        s = base64_data_uri(w.a, "application/octet-stream", w.bin.data, w.bin.size, &text);
        if (!s)
            s = json_put(buffer, "uri", text);
    }
    /* compressed outputs print floats with 9 significant digits, which
     * still give back every float32 exactly (plain outputs keep jansson's
     * 17, byte for byte as they always were) */
    bool packed = gltf->compression != GEO_GLTF_COMPRESS_NONE || gltf->quantize;
    char *json = s ? NULL : json_dumps(root, JSON_COMPACT | (packed ? JSON_REAL_PRECISION(9) : 0));
    if (!s && !json)
        s = geo_fail_oom();
    if (!s && glb) {
        s = write_glb(out, name, json, &w.bin);
    } else if (!s) {
        if (path && w.bin.size) {
            geo_output bout;
            s = geo_output_open_hooked(&bout, bin_path, w.a, options->temp_file_hook, options->temp_file_user);
            if (!s) {
                s = write_all(bout.file, bin_path, w.bin.data, w.bin.size);
                if (s)
                    geo_output_abort(&bout);
                else
                    s = geo_output_commit(&bout);
            }
        }
        if (!s)
            s = write_all(out, name, json, strlen(json));
        if (!s)
            s = write_all(out, name, "\n", 1);
    }
    free(json); /* jansson's own allocation */
    json_decref(root);
    json_decref(w.views);
    json_decref(w.accessors);
    geo_free_array(w.a, w.image_map, scene->image_count + 1, sizeof *w.image_map);
    geo_free_array(w.a, w.texture_map, scene->texture_count + 1, sizeof *w.texture_map);
    geo_free(w.bin.a, w.bin.data, w.bin.capacity);
    return s;
}
