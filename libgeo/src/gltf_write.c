/* The glTF 2.0 writer: a geo_mesh as one node, one mesh and a primitive per
 * material (triangles; lines and points as primitives of their own), its
 * attributes as float accessors (positions, normals, uvs, colours: written
 * bit-exact, never quantized), indices as unsigned ints, POSITION with its
 * min / max as the spec requires; every view 4-byte aligned. A .glb holds
 * the buffer as its BIN chunk; a .gltf names `<stem>.bin` beside it (written
 * first, atomically), or on stdout embeds the buffer as a data URI.
 * Materials map OBJ's subset: Kd and d → baseColorFactor, Ke → emissive,
 * map_Kd → a base colour texture and map_bump → a normal texture (their
 * image URIs the paths as written, or the images embedded in a .glb written
 * with a source path). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/gltf.h"
#include "internal/gltf_io.h"
#include "internal/output.h"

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
    memcpy(b->data + b->size, data, n);
    b->size += n;
    while (b->size % 4) /* every view starts 4-byte aligned */
        b->data[b->size++] = 0;
    return GEO_OK;
}

/* A buffer view of the bytes appended by `append`, and its accessor. */
static geo_status add_view(json_t *views, size_t offset, size_t length, int target)
{
    json_t *v = json_pack("{s:i,s:I,s:I}", "buffer", 0, "byteOffset", (json_int_t)offset, "byteLength",
                          (json_int_t)length);
    if (!v || (target && json_object_set_new(v, "target", json_integer(target))) || json_array_append_new(views, v))
        return geo_fail_oom();
    return GEO_OK;
}

static geo_status add_accessor(json_t *accessors, size_t view, int type, size_t count, const char *kind,
                               json_t *min, json_t *max)
{
    json_t *a = json_pack("{s:I,s:i,s:I,s:s}", "bufferView", (json_int_t)view, "componentType", type, "count",
                          (json_int_t)count, "type", kind);
    if (!a)
        return geo_fail_oom();
    if (min && max) {
        json_object_set_new(a, "min", min);
        json_object_set_new(a, "max", max);
    }
    return json_array_append_new(accessors, a) ? geo_fail_oom() : GEO_OK;
}

typedef struct writer {
    const geo_mesh *mesh;
    const geo_write_options *options;
    byte_buffer bin;
    json_t *root, *views, *accessors;
    json_int_t position, normal, uv, color; /* accessor ids, -1 when absent */
    bool embed_images; /* a .glb of a mesh with a source: maps are image files to embed */
} writer;

static geo_status add_attribute(writer *w, const float *data, uint32_t width, const char *kind, json_int_t *id)
{
    size_t offset = w->bin.size, n = (size_t)w->mesh->vertex_count * width;
    geo_status s = bb_append(&w->bin, data, n * sizeof(float));
    if (!s)
        s = add_view(w->views, offset, n * sizeof(float), 34962 /* ARRAY_BUFFER */);
    json_t *min = NULL, *max = NULL;
    if (!s && width == 3 && data == w->mesh->positions) {
        float lo[3], hi[3];
        for (int k = 0; k < 3; k++)
            lo[k] = hi[k] = data[k];
        for (size_t i = 0; i < w->mesh->vertex_count; i++)
            for (int k = 0; k < 3; k++) {
                float x = data[i * 3 + k];
                lo[k] = x < lo[k] ? x : lo[k];
                hi[k] = x > hi[k] ? x : hi[k];
            }
        min = json_pack("[f,f,f]", (double)lo[0], (double)lo[1], (double)lo[2]);
        max = json_pack("[f,f,f]", (double)hi[0], (double)hi[1], (double)hi[2]);
        if (!min || !max)
            s = geo_fail_oom();
    }
    if (!s) {
        *id = (json_int_t)json_array_size(w->accessors);
        s = add_accessor(w->accessors, json_array_size(w->views) - 1, GEO_GLTF_FLOAT, w->mesh->vertex_count, kind,
                         min, max);
    } else {
        json_decref(min);
        json_decref(max);
    }
    return s;
}

/* glTF requires unit NORMALs (the validator allows 5e-5 of error); a mesh's
 * normals may be of any length (OBJ's vn are not normalized by the reader).
 * Normals further than 1e-5 from unit length are normalized in a copy, zero
 * or non-finite ones written as +Z; the others stay bit-exact. *fixed is
 * NULL when none needed it. */
static geo_status unit_normals(writer *w, float **fixed, size_t *changed, size_t *zero)
{
    const geo_mesh *m = w->mesh;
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

/* A primitive of `count` indices in `mode` with material `material` (or none). */
static geo_status add_primitive(writer *w, json_t *primitives, const uint32_t *indices, size_t count, int mode,
                                uint32_t material)
{
    if (!count)
        return GEO_OK;
    size_t offset = w->bin.size;
    geo_status s = bb_append(&w->bin, indices, count * sizeof *indices);
    if (!s)
        s = add_view(w->views, offset, count * sizeof *indices, 34963 /* ELEMENT_ARRAY_BUFFER */);
    json_int_t accessor = (json_int_t)json_array_size(w->accessors);
    if (!s)
        s = add_accessor(w->accessors, json_array_size(w->views) - 1, GEO_GLTF_UNSIGNED_INT, count, "SCALAR", NULL,
                         NULL);
    if (s)
        return s;
    json_t *attributes = json_pack("{s:I}", "POSITION", w->position);
    if (!attributes)
        return geo_fail_oom();
    if (w->normal >= 0)
        json_object_set_new(attributes, "NORMAL", json_integer(w->normal));
    if (w->uv >= 0)
        json_object_set_new(attributes, "TEXCOORD_0", json_integer(w->uv));
    if (w->color >= 0)
        json_object_set_new(attributes, "COLOR_0", json_integer(w->color));
    json_t *p = json_pack("{s:o,s:I,s:i}", "attributes", attributes, "indices", accessor, "mode", mode);
    if (!p)
        return geo_fail_oom();
    if (material != GEO_NO_MATERIAL && material < w->mesh->material_count)
        json_object_set_new(p, "material", json_integer(material));
    return json_array_append_new(primitives, p) ? geo_fail_oom() : GEO_OK;
}

/* Faces fan-triangulated (§4.13), one primitive per material in the order
 * materials are first used. */
static geo_status add_faces(writer *w, json_t *primitives)
{
    const geo_mesh *m = w->mesh;
    uint64_t total = geo_mesh_triangle_count(m) * 3;
    if (!total)
        return GEO_OK;
    const geo_allocator *a = m->allocator;
    uint32_t *idx = geo_alloc_array(a, total, sizeof *idx);
    bool *done = geo_alloc_zeroed(a, (size_t)m->material_count + 1);
    geo_status s = idx && done ? GEO_OK : geo_fail_oom();
    for (uint32_t f0 = 0; f0 < m->face_count && !s; f0++) {
        uint32_t mat = m->face_materials ? m->face_materials[f0] : GEO_NO_MATERIAL;
        uint32_t slot = mat < m->material_count ? mat : m->material_count;
        if (done[slot])
            continue;
        done[slot] = true;
        size_t n = 0;
        for (uint32_t f = f0; f < m->face_count; f++) {
            uint32_t fm = m->face_materials ? m->face_materials[f] : GEO_NO_MATERIAL;
            if ((fm < m->material_count ? fm : m->material_count) != slot)
                continue;
            const uint32_t *c = geo_mesh_face(m, f);
            for (uint32_t k = 1; k + 1 < geo_mesh_face_size(m, f); k++) {
                idx[n++] = c[0];
                idx[n++] = c[k];
                idx[n++] = c[k + 1];
            }
        }
        s = add_primitive(w, primitives, idx, n, 4, slot < m->material_count ? slot : GEO_NO_MATERIAL);
    }
    geo_free_array(a, idx, total, sizeof *idx);
    geo_free(a, done, (size_t)m->material_count + 1);
    return s;
}

static geo_status add_lines_and_points(writer *w, json_t *primitives)
{
    const geo_mesh *m = w->mesh;
    uint64_t segments = 0;
    for (uint32_t l = 0; l < m->line_count; l++)
        segments += m->line_offsets[l + 1] - m->line_offsets[l] - 1;
    geo_status s = GEO_OK;
    if (segments) {
        uint32_t *idx = geo_alloc_array(m->allocator, segments * 2, sizeof *idx);
        if (!idx)
            return geo_fail_oom();
        size_t n = 0;
        for (uint32_t l = 0; l < m->line_count; l++)
            for (uint32_t i = m->line_offsets[l]; i + 1 < m->line_offsets[l + 1]; i++) {
                idx[n++] = m->line_indices[i];
                idx[n++] = m->line_indices[i + 1];
            }
        s = add_primitive(w, primitives, idx, n, 1, GEO_NO_MATERIAL);
        geo_free_array(m->allocator, idx, segments * 2, sizeof *idx);
    }
    if (!s && m->point_count)
        s = add_primitive(w, primitives, m->point_indices, m->point_count, 0, GEO_NO_MATERIAL);
    return s;
}

/* An image file's bytes, verbatim, as a buffer view of the BIN chunk; none
 * (with a warning) for a file that is neither PNG nor JPEG, the two image
 * types of core glTF. */
static geo_status embedded_image(writer *w, const char *file, json_t **image)
{
    *image = NULL;
    FILE *in = fopen(file, "rb");
    if (!in)
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", file, strerror(errno));
    long size = fseek(in, 0, SEEK_END) == 0 ? ftell(in) : -1;
    if (size < 0 || fseek(in, 0, SEEK_SET) != 0) {
        fclose(in);
        return geo_fail(GEO_ERR_IO, "%s: cannot read: %s", file, strerror(errno));
    }
    if ((unsigned long)size > UINT32_MAX) {
        fclose(in);
        return geo_fail(GEO_ERR_LIMIT, "%s: %ld bytes do not fit a GLB", file, size);
    }
    unsigned char *bytes = geo_alloc(w->bin.a, (size_t)size + 1);
    if (!bytes) {
        fclose(in);
        return geo_fail_oom();
    }
    size_t n = fread(bytes, 1, (size_t)size, in);
    fclose(in);
    geo_status s = n == (size_t)size ? GEO_OK : geo_fail(GEO_ERR_IO, "%s: read failed", file);
    const char *mime = NULL;
    if (n >= 8 && memcmp(bytes, "\x89PNG\r\n\x1a\n", 8) == 0)
        mime = "image/png";
    else if (n >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF)
        mime = "image/jpeg";
    if (!s && !mime && w->options->warning_hook) {
        char message[4200];
        snprintf(message, sizeof message, "texture %s is neither PNG nor JPEG: left out of the .glb", file);
        w->options->warning_hook(w->options->warning_user, message);
    }
    if (!s && mime) {
        size_t offset = w->bin.size;
        s = bb_append(&w->bin, bytes, n);
        if (!s)
            s = add_view(w->views, offset, n, 0);
        if (!s) {
            /* the file's base name as the image's name: reading the .glb back
             * into OBJ/MTL names the texture by it again */
            const char *base = strrchr(file, '/');
            *image = json_pack("{s:I,s:s}", "bufferView", (json_int_t)json_array_size(w->views) - 1, "mimeType", mime);
            if (*image)
                json_object_set_new(*image, "name", json_string(base ? base + 1 : file));
            if (!*image)
                s = geo_fail_oom();
        }
    }
    geo_free(w->bin.a, bytes, (size_t)size + 1);
    return s;
}

static geo_status add_materials(writer *w)
{
    const geo_mesh *m = w->mesh;
    if (!m->material_count)
        return GEO_OK;
    json_t *materials = json_array(), *images = json_array(), *textures = json_array();
    if (!materials || !images || !textures) {
        json_decref(materials), json_decref(images), json_decref(textures);
        return geo_fail_oom();
    }
    json_object_set_new(w->root, "materials", materials);
    /* each material's base colour and normal texture ids, -1 for none */
    json_int_t *texture_of = geo_alloc_array(m->allocator, (uint64_t)m->material_count * 2, sizeof *texture_of);
    geo_status s = texture_of ? GEO_OK : geo_fail_oom();
    for (uint64_t i = 0; texture_of && i < (uint64_t)m->material_count * 2; i++)
        texture_of[i] = -1;
    for (uint32_t i = 0; !s && i < m->material_count; i++) {
        const geo_material *mt = &m->materials[i];
        json_t *pbr = json_pack("{s:[f,f,f,f],s:f,s:f}", "baseColorFactor", (double)mt->diffuse[0],
                                (double)mt->diffuse[1], (double)mt->diffuse[2], (double)mt->opacity,
                                "metallicFactor", 0.0, "roughnessFactor", 1.0);
        json_t *o = pbr ? json_pack("{s:o}", "pbrMetallicRoughness", pbr) : NULL;
        if (!o) {
            s = geo_fail_oom();
            break;
        }
        if (mt->name)
            json_object_set_new(o, "name", json_string(mt->name));
        if (mt->emissive[0] || mt->emissive[1] || mt->emissive[2])
            json_object_set_new(o, "emissiveFactor", json_pack("[f,f,f]", (double)mt->emissive[0],
                                                               (double)mt->emissive[1], (double)mt->emissive[2]));
        if (mt->opacity < 1.0f)
            json_object_set_new(o, "alphaMode", json_string("BLEND"));
        /* map_Kd → baseColorTexture, map_bump → normalTexture */
        const char *maps[2] = {mt->map_diffuse, mt->map_bump};
        for (int k = 0; k < 2; k++) {
            /* materials sharing an image share its texture (and its bytes in a .glb) */
            json_int_t t = -1;
            for (uint32_t j = 0; maps[k] && j <= i && t < 0; j++) {
                const geo_material *other = &m->materials[j];
                const char *seen[2] = {other->map_diffuse, other->map_bump};
                for (int q = 0; q < (j < i ? 2 : k) && t < 0; q++)
                    if (seen[q] && strcmp(seen[q], maps[k]) == 0)
                        t = texture_of[j * 2 + (uint32_t)q];
            }
            if (t >= 0) {
                texture_of[i * 2 + (uint32_t)k] = t;
                if (k == 0)
                    json_object_set_new(pbr, "baseColorTexture", json_pack("{s:I}", "index", t));
                else
                    json_object_set_new(o, "normalTexture", json_pack("{s:I}", "index", t));
                continue;
            }
            json_t *image = NULL;
            if (maps[k] && w->embed_images) {
                s = embedded_image(w, maps[k], &image);
                if (s)
                    break;
            } else if (maps[k]) {
                /* json_pack refuses a path that is not UTF-8: such a map is left out */
                image = json_pack("{s:s}", "uri", maps[k]);
            }
            if (!image)
                continue;
            t = (json_int_t)json_array_size(textures);
            texture_of[i * 2 + (uint32_t)k] = t;
            json_array_append_new(images, image);
            json_array_append_new(textures, json_pack("{s:I}", "source", t));
            if (k == 0)
                json_object_set_new(pbr, "baseColorTexture", json_pack("{s:I}", "index", t));
            else
                json_object_set_new(o, "normalTexture", json_pack("{s:I}", "index", t));
        }
        if (s)
            json_decref(o);
        else if (json_array_append_new(materials, o))
            s = geo_fail_oom();
    }
    geo_free_array(m->allocator, texture_of, (uint64_t)m->material_count * 2, sizeof *texture_of);
    if (!s && json_array_size(images)) {
        json_object_set_new(w->root, "images", images);
        json_object_set_new(w->root, "textures", textures);
    } else {
        json_decref(images);
        json_decref(textures);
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

geo_status geo_gltf_write_stream(FILE *out, const char *path, const geo_mesh *mesh, const geo_write_options *options,
                                 bool glb)
{
    const char *name = path ? path : "<stdout>";
    writer w;
    memset(&w, 0, sizeof w);
    w.mesh = mesh;
    w.options = options;
    w.bin.a = mesh->allocator;
    w.position = w.normal = w.uv = w.color = -1;
    w.embed_images = glb && path && options->source_path;
    w.root = json_pack("{s:{s:s,s:s}}", "asset", "version", "2.0", "generator", "libgeo");
    w.views = json_array();
    w.accessors = json_array();
    json_t *primitives = json_array();
    geo_status s = w.root && w.views && w.accessors && primitives ? GEO_OK : geo_fail_oom();
    if (!s && mesh->vertex_count) {
        s = add_attribute(&w, mesh->positions, 3, "VEC3", &w.position);
        if (!s && mesh->normals && !options->no_normals) {
            float *fixed;
            size_t changed, zero;
            s = unit_normals(&w, &fixed, &changed, &zero);
            if (!s)
                s = add_attribute(&w, fixed ? fixed : mesh->normals, 3, "VEC3", &w.normal);
            if (fixed && options->warning_hook) {
                char message[256];
                snprintf(message, sizeof message,
                         "%zu normals not of unit length (glTF requires unit normals) were normalized, "
                         "%zu of them zero or not finite written as +Z", changed, zero);
                options->warning_hook(options->warning_user, message);
            }
            if (fixed)
                geo_free_array(mesh->allocator, fixed, (uint64_t)mesh->vertex_count * 3, sizeof *fixed);
        }
        if (!s && mesh->uvs && !options->no_uvs)
            s = add_attribute(&w, mesh->uvs, 2, "VEC2", &w.uv);
        if (!s && mesh->colors && !options->no_colors)
            s = add_attribute(&w, mesh->colors, 4, "VEC4", &w.color);
        if (!s)
            s = add_faces(&w, primitives);
        if (!s)
            s = add_lines_and_points(&w, primitives);
    }
    if (!s && !options->no_materials)
        s = add_materials(&w);
    char bin_path[4096], uri[4096 * 3];
    if (!s && !glb && path)
        s = bin_path_for(path, bin_path, sizeof bin_path, uri, sizeof uri);
    if (!s && json_array_size(primitives)) {
        json_t *buffer = json_pack("{s:I}", "byteLength", (json_int_t)w.bin.size);
        if (!glb && path)
            json_object_set_new(buffer, "uri", json_string(uri));
        json_object_set_new(w.root, "meshes", json_pack("[{s:O}]", "primitives", primitives));
        json_object_set_new(w.root, "nodes", json_pack("[{s:i}]", "mesh", 0));
        json_object_set_new(w.root, "buffers", json_pack("[o]", buffer));
        json_object_set_new(w.root, "bufferViews", json_incref(w.views));
        json_object_set_new(w.root, "accessors", json_incref(w.accessors));
        if (!glb && !path) {
            /* stdout has no side file: the buffer goes into the JSON as a data URI */
            static const char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
            size_t n = w.bin.size, len = 37 + (n + 2) / 3 * 4 + 1;
            char *text = geo_alloc(mesh->allocator, len);
            if (!text) {
                s = geo_fail_oom();
            } else {
                size_t o = (size_t)sprintf(text, "data:application/octet-stream;base64,");
                for (size_t i = 0; i < n; i += 3) {
                    uint32_t v = (uint32_t)w.bin.data[i] << 16 | (i + 1 < n ? (uint32_t)w.bin.data[i + 1] << 8 : 0) |
                                 (i + 2 < n ? w.bin.data[i + 2] : 0);
                    text[o++] = alphabet[v >> 18 & 63];
                    text[o++] = alphabet[v >> 12 & 63];
                    text[o++] = i + 1 < n ? alphabet[v >> 6 & 63] : '=';
                    text[o++] = i + 2 < n ? alphabet[v & 63] : '=';
                }
                text[o] = '\0';
                json_object_set_new(buffer, "uri", json_string(text));
                geo_free(mesh->allocator, text, len);
            }
        }
    }
    if (!json_array_size(primitives))
        w.bin.size = 0; /* nothing refers to the vertices: no buffer */
    json_decref(primitives);
    if (!s)
        json_object_set_new(w.root, "scenes", json_pack("[{s:[i]}]", "nodes", 0));
    if (!s && !json_object_get(w.root, "nodes"))
        json_object_set_new(w.root, "scenes", json_pack("[{}]"));
    if (!s)
        json_object_set_new(w.root, "scene", json_integer(0));
    char *json = s ? NULL : json_dumps(w.root, JSON_COMPACT);
    if (!s && !json)
        s = geo_fail_oom();
    if (!s && glb) {
        s = write_glb(out, name, json, &w.bin);
    } else if (!s) {
        if (path && w.bin.size) {
            geo_output bout;
            s = geo_output_open(&bout, bin_path, mesh->allocator);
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
    json_decref(w.root);
    json_decref(w.views);
    json_decref(w.accessors);
    geo_free(w.bin.a, w.bin.data, w.bin.capacity);
    return s;
}
