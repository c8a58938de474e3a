/* glTF meshes (glTF 2.0 §3.7.2): each primitive's attributes and indices
 * into a geo_mesh of its own; strips and fans become triangles, lines and
 * points the mesh's polylines and points. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/format_io.h"
#include "internal/gltf.h"

/* An attribute accessor decoded to `want` floats per element (fewer
 * components padded with `pad`, e.g. an RGB colour's alpha of 1). */
static geo_status read_attribute(geo_gltf_ctx *c, int32_t index, const char *path, uint32_t min_components,
                                 uint32_t max_components, uint32_t want, float pad, uint64_t expected_count,
                                 float *out)
{
    geo_gltf_accessor a;
    geo_status s = geo_gltf_accessor_get(c, (uint32_t)index, &a);
    if (s)
        return s;
    if (a.components < min_components || a.components > max_components)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "accessor %d has %u components per element", index,
                             a.components);
    if (a.count != expected_count)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "accessor %d has %llu elements, POSITION has %llu",
                             index, (unsigned long long)a.count, (unsigned long long)expected_count);
    if (a.components == want) {
        char where[96];
        snprintf(where, sizeof where, "accessors[%d]", index);
        return geo_gltf_accessor_floats(c, &a, where, out);
    }
    float *tmp = geo_alloc_array(c->allocator, a.count * a.components, sizeof *tmp);
    if (!tmp)
        return geo_fail_oom();
    char where[96];
    snprintf(where, sizeof where, "accessors[%d]", index);
    s = geo_gltf_accessor_floats(c, &a, where, tmp);
    for (uint64_t i = 0; i < a.count && !s; i++)
        for (uint32_t k = 0; k < want; k++)
            out[i * want + k] = k < a.components ? tmp[i * a.components + k] : pad;
    geo_free_array(c->allocator, tmp, a.count * a.components, sizeof *tmp);
    return s;
}

static geo_status check_finite(const geo_gltf_ctx *c, const float *v, uint64_t n, const char *path)
{
    for (uint64_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "element %llu is not finite",
                                 (unsigned long long)(i / 3));
    return GEO_OK;
}

static geo_status attribute_index(geo_gltf_ctx *c, json_t *attributes, const char *key, const char *path,
                                  int32_t *out)
{
    return geo_gltf_get_index(c, attributes, key, path, c->accessor_count, "accessor", out);
}

/* The faces, lines or points of a primitive from its corner sequence. */
static geo_status build_elements(geo_gltf_ctx *c, geo_mesh *m, geo_primitive_mode mode, const uint32_t *idx,
                                 uint64_t n, const char *path)
{
    geo_status s = GEO_OK;
    switch (mode) {
    case GEO_PRIMITIVE_TRIANGLES:
        if (n % 3)
            geo_read_warn(c->stats, "%s: %s: %llu indices are not whole triangles; the last %llu are ignored",
                          c->name, path, (unsigned long long)n, (unsigned long long)(n % 3));
        return n >= 3 ? geo_mesh_add_faces(m, idx, (uint32_t)(n / 3), 3) : GEO_OK;
    case GEO_PRIMITIVE_TRIANGLE_STRIP:
    case GEO_PRIMITIVE_TRIANGLE_FAN: {
        if (n < 3)
            return GEO_OK;
        uint64_t t = n - 2;
        uint32_t *tri = geo_alloc_array(c->allocator, t * 3, sizeof *tri);
        if (!tri)
            return geo_fail_oom();
        for (uint64_t i = 0; i < t; i++) {
            uint32_t *o = tri + i * 3;
            if (mode == GEO_PRIMITIVE_TRIANGLE_FAN) {
                o[0] = idx[i + 1], o[1] = idx[i + 2], o[2] = idx[0];
            } else if (i % 2 == 0) {
                o[0] = idx[i], o[1] = idx[i + 1], o[2] = idx[i + 2];
            } else {
                /* every other strip triangle is wound the other way (§3.7.2.1) */
                o[0] = idx[i], o[1] = idx[i + 2], o[2] = idx[i + 1];
            }
        }
        s = geo_mesh_add_faces(m, tri, (uint32_t)t, 3);
        geo_free_array(c->allocator, tri, t * 3, sizeof *tri);
        return s;
    }
    case GEO_PRIMITIVE_POINTS:
        for (uint64_t i = 0; i < n && !s; i++)
            s = geo_mesh_add_point(m, idx[i]);
        return s;
    case GEO_PRIMITIVE_LINES:
        for (uint64_t i = 0; i + 1 < n && !s; i += 2)
            s = geo_mesh_add_line(m, idx + i, 2);
        return s;
    case GEO_PRIMITIVE_LINE_STRIP:
        return n >= 2 ? geo_mesh_add_line(m, idx, (uint32_t)n) : GEO_OK;
    case GEO_PRIMITIVE_LINE_LOOP: {
        if (n < 2)
            return GEO_OK;
        uint32_t *loop = geo_alloc_array(c->allocator, n + 1, sizeof *loop);
        if (!loop)
            return geo_fail_oom();
        memcpy(loop, idx, (size_t)n * sizeof *loop);
        loop[n] = idx[0];
        s = geo_mesh_add_line(m, loop, (uint32_t)(n + 1));
        geo_free_array(c->allocator, loop, n + 1, sizeof *loop);
        return s;
    }
    }
    return s;
}

/* glTF §3.7.2.1: every attribute is an accessor, and the sets of an indexed
 * semantic (TEXCOORD_n, COLOR_n, JOINTS_n, WEIGHTS_n) start at 0 and are
 * consecutive, written without leading zeros. */
static geo_status check_attributes(geo_gltf_ctx *c, json_t *attributes, const char *path)
{
    static const char *const indexed[] = {"TEXCOORD_", "COLOR_", "JOINTS_", "WEIGHTS_"};
    const char *key;
    json_t *value;
    json_object_foreach(attributes, key, value)
    {
        int32_t index;
        geo_status s = geo_gltf_get_index(c, attributes, key, path, c->accessor_count, "accessor", &index);
        if (s)
            return s;
        for (size_t k = 0; k < GEO_COUNT_OF(indexed); k++) {
            size_t n = strlen(indexed[k]);
            if (strncmp(key, indexed[k], n) != 0)
                continue;
            const char *digits = key + n;
            bool valid = digits[0] && (digits[0] != '0' || !digits[1]) && strspn(digits, "0123456789") == strlen(digits) &&
                         strlen(digits) < 6;
            long set = valid ? strtol(digits, NULL, 10) : -1;
            char previous[32];
            snprintf(previous, sizeof previous, "%s%ld", indexed[k], set - 1);
            if (!valid || (set > 0 && !json_object_get(attributes, previous)))
                return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path,
                                     "%.40s without %s (the sets of an indexed attribute start at 0 and are "
                                     "consecutive)",
                                     key, valid ? previous : "a valid set number");
        }
    }
    return GEO_OK;
}

/* The accessors a primitive's vertices come from, to find primitives that share them. */
typedef struct vertex_key {
    int32_t accessor[4]; /* POSITION, NORMAL, TEXCOORD_0, COLOR_0 */
    bool compressed;
} vertex_key;

static geo_status read_primitive(geo_gltf_ctx *c, json_t *obj, const char *path, const geo_scene *scene,
                                 geo_scene_primitive *p, vertex_key *key)
{
    json_t *attributes;
    uint64_t mode = GEO_PRIMITIVE_TRIANGLES;
    int32_t indices, position, normal, uv, color;
    geo_status s = geo_gltf_get_object(c, obj, "attributes", path, &attributes);
    if (!s && !attributes)
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "no attributes");
    if (!s)
        s = geo_gltf_get_uint(c, obj, "mode", path, false, 6, &mode);
    if (!s)
        s = geo_gltf_get_index(c, obj, "material", path, scene->material_count, "material", &p->material);
    if (!s)
        s = geo_gltf_get_index(c, obj, "indices", path, c->accessor_count, "accessor", &indices);
    char apath[128];
    snprintf(apath, sizeof apath, "%s.attributes", path);
    if (!s)
        s = check_attributes(c, attributes, apath);
    if (!s)
        s = attribute_index(c, attributes, "POSITION", apath, &position);
    if (!s)
        s = attribute_index(c, attributes, "NORMAL", apath, &normal);
    if (!s)
        s = attribute_index(c, attributes, "TEXCOORD_0", apath, &uv);
    if (!s)
        s = attribute_index(c, attributes, "COLOR_0", apath, &color);
    if (s)
        return s;
    p->mode = (geo_primitive_mode)mode;
    key->accessor[0] = position, key->accessor[1] = normal, key->accessor[2] = uv, key->accessor[3] = color;
    key->compressed = json_object_get(obj, "extensions") != NULL;
    if (position < 0)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, apath, "no POSITION");
    if (json_object_get(obj, "targets"))
        geo_read_warn(c->stats, "%s: %s: morph targets are not read (the base shape is kept)", c->name, path);

    geo_gltf_accessor pa;
    s = geo_gltf_accessor_get(c, (uint32_t)position, &pa);
    if (s)
        return s;
    if (pa.count >= UINT32_MAX)
        return geo_gltf_fail(c, GEO_ERR_LIMIT, apath, "POSITION has %llu elements (2^32 - 1 at most)",
                             (unsigned long long)pa.count);
    uint32_t nv = (uint32_t)pa.count;
    unsigned attrs = (normal >= 0 ? GEO_ATTR_NORMAL : 0) | (uv >= 0 ? GEO_ATTR_UV : 0) |
                     (color >= 0 ? GEO_ATTR_COLOR : 0);
    char where[160];
    geo_mesh *m;
    s = geo_mesh_create(c->allocator, &m);
    if (s)
        return s;
    p->mesh = m;
#ifdef GEO_HAVE_DRACO
    /* Compressed geometry replaces the accessors' (which then have no
     * data, or an uncompressed fallback when the extension is optional). */
    json_t *ext = json_object_get(obj, "extensions");
    json_t *draco = json_is_object(ext) ? json_object_get(ext, "KHR_draco_mesh_compression") : NULL;
    if (draco) {
        if (!json_is_object(draco))
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "extensions.KHR_draco_mesh_compression: expected an object");
        if (p->mode != GEO_PRIMITIVE_TRIANGLES && p->mode != GEO_PRIMITIVE_TRIANGLE_STRIP &&
            p->mode != GEO_PRIMITIVE_TRIANGLE_FAN)
            return geo_gltf_fail(c, GEO_ERR_UNSUPPORTED, path, "Draco-compressed %s",
                                 geo_primitive_mode_name(p->mode));
        s = geo_gltf_read_draco_primitive(c, draco, path, pa.count, m);
        snprintf(where, sizeof where, "%s.POSITION", apath);
        return s ? s : check_finite(c, m->positions, (uint64_t)m->vertex_count * 3, where);
    }
#endif
    s = geo_mesh_enable_attributes(m, attrs);
    if (!s)
        s = geo_mesh_add_vertices(m, nv, NULL);
    snprintf(where, sizeof where, "%s.POSITION", apath);
    if (!s)
        s = read_attribute(c, position, where, 3, 3, 3, 0, nv, m->positions);
    if (!s)
        s = check_finite(c, m->positions, (uint64_t)nv * 3, where);
    snprintf(where, sizeof where, "%s.NORMAL", apath);
    if (!s && normal >= 0)
        s = read_attribute(c, normal, where, 3, 3, 3, 0, nv, m->normals);
    if (!s && normal >= 0)
        s = check_finite(c, m->normals, (uint64_t)nv * 3, where);
    snprintf(where, sizeof where, "%s.TEXCOORD_0", apath);
    if (!s && uv >= 0)
        s = read_attribute(c, uv, where, 2, 2, 2, 0, nv, m->uvs);
    snprintf(where, sizeof where, "%s.COLOR_0", apath);
    if (!s && color >= 0)
        s = read_attribute(c, color, where, 3, 4, 4, 1.0f, nv, m->colors);
    if (s)
        return s;

    /* The corner sequence: the indices, or 0 .. n-1 for a non-indexed primitive. */
    uint64_t n = nv;
    uint32_t *idx;
    snprintf(where, sizeof where, "%s.indices", path);
    if (indices >= 0) {
        geo_gltf_accessor ia;
        s = geo_gltf_accessor_get(c, (uint32_t)indices, &ia);
        if (s)
            return s;
        n = ia.count;
        idx = geo_alloc_array(c->allocator, n, sizeof *idx);
        if (!idx)
            return geo_fail_oom();
        char ipath[64];
        snprintf(ipath, sizeof ipath, "accessors[%d]", indices);
        s = geo_gltf_accessor_uints(c, &ia, ipath, idx);
        for (uint64_t i = 0; i < n && !s; i++)
            if (idx[i] >= nv)
                s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "index %u out of range (%u vertices)", idx[i], nv);
    } else {
        idx = geo_alloc_array(c->allocator, n, sizeof *idx);
        if (!idx)
            return geo_fail_oom();
        for (uint64_t i = 0; i < n; i++)
            idx[i] = (uint32_t)i;
    }
    if (!s && n > UINT32_MAX / 3)
        s = geo_gltf_fail(c, GEO_ERR_LIMIT, where, "%llu corners (2^32 / 3 at most)", (unsigned long long)n);
    if (!s)
        s = build_elements(c, m, p->mode, idx, n, where);
    geo_free_array(c->allocator, idx, n, sizeof *idx);
    return s;
}

geo_status geo_gltf_read_meshes(geo_gltf_ctx *c, geo_scene *scene)
{
    json_t *arr;
    uint32_t n;
    geo_status s = geo_gltf_top_array(c, "meshes", &arr, &n);
    if (s || !n)
        return s;
    if ((s = geo_gltf_alloc_array(c, n, sizeof *scene->meshes, "meshes", (void **)&scene->meshes)))
        return s;
    scene->mesh_count = n;
    for (uint32_t i = 0; i < n && !s; i++) {
        json_t *obj = json_array_get(arr, i), *prims;
        geo_scene_mesh *mesh = &scene->meshes[i];
        char path[64];
        snprintf(path, sizeof path, "meshes[%u]", i);
        const char *name;
        s = geo_gltf_get_string(c, obj, "name", path, &name);
        if (!s)
            s = geo_gltf_strdup(c, name, &mesh->name);
        if (!s)
            s = geo_gltf_get_array(c, obj, "primitives", path, &prims);
        if (!s && (!prims || json_array_size(prims) == 0))
            s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "no primitives");
        if (s)
            break;
        size_t np = json_array_size(prims);
        if (np > UINT32_MAX || geo_array_bytes(np, sizeof *mesh->primitives) > c->memory_limit) {
            s = geo_gltf_fail(c, GEO_ERR_LIMIT, path, "%zu primitives", np);
            break;
        }
        mesh->primitives = geo_alloc_zeroed(c->allocator, geo_array_bytes(np, sizeof *mesh->primitives));
        if (!mesh->primitives) {
            s = geo_fail_oom();
            break;
        }
        mesh->primitive_count = (uint32_t)np;
        vertex_key *keys = geo_alloc_array(c->allocator, np, sizeof *keys);
        if (!keys) {
            s = geo_fail_oom();
            break;
        }
        for (uint32_t p = 0; p < np && !s; p++) {
            char ppath[96];
            snprintf(ppath, sizeof ppath, "%s.primitives[%u]", path, p);
            geo_scene_primitive *pr = &mesh->primitives[p];
            pr->material = pr->vertex_source = GEO_SCENE_NONE;
            json_t *po = json_array_get(prims, p);
            if (!json_is_object(po))
                s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, ppath, "expected an object");
            else
                s = read_primitive(c, po, ppath, scene, pr, &keys[p]);
            for (uint32_t q = 0; q < p && !s && !keys[p].compressed; q++)
                if (!keys[q].compressed && memcmp(keys[q].accessor, keys[p].accessor, sizeof keys[p].accessor) == 0) {
                    pr->vertex_source = mesh->primitives[q].vertex_source >= 0 ? mesh->primitives[q].vertex_source
                                                                               : (int32_t)q;
                    break;
                }
        }
        geo_free_array(c->allocator, keys, np, sizeof *keys);
    }
    return s;
}
