/* glTF images, samplers, textures and metallic-roughness materials
 * (glTF 2.0 §3.8, §3.9), with KHR_materials_unlit and KHR_texture_transform. */
#include <stdio.h>
#include <string.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/gltf.h"

/* A zeroed array of `count` elements for the scene (NULL for none). */
static geo_status read_image(geo_gltf_ctx *c, json_t *obj, uint32_t index, geo_scene_image *im)
{
    char path[64];
    snprintf(path, sizeof path, "images[%u]", index);
    const char *name, *uri, *mime;
    int32_t view;
    im->buffer_view = GEO_SCENE_NONE;
    geo_status s = geo_gltf_get_string(c, obj, "name", path, &name);
    if (!s)
        s = geo_gltf_get_string(c, obj, "uri", path, &uri);
    if (!s)
        s = geo_gltf_get_string(c, obj, "mimeType", path, &mime);
    if (!s)
        s = geo_gltf_get_index(c, obj, "bufferView", path, c->view_count, "buffer view", &view);
    if (!s)
        s = geo_gltf_strdup(c, name, &im->name);
    if (!s)
        s = geo_gltf_strdup(c, mime, &im->mime_type);
    if (s)
        return s;
    if (uri && view >= 0)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "both uri and bufferView");
    if (uri && strncmp(uri, "data:", 5) == 0) {
        char where[80];
        snprintf(where, sizeof where, "%s.uri", path);
        return geo_gltf_decode_data_uri(c, uri, where, &im->data, &im->size);
    }
    if (uri)
        return geo_gltf_strdup(c, uri, &im->uri);
    if (view >= 0) {
        /* The bytes as they are: the image is never decoded here. */
        const geo_gltf_bytes *b = &c->views[view].bytes;
        if (b->size > SIZE_MAX)
            return geo_fail_oom();
        im->data = geo_alloc(c->allocator, (size_t)b->size);
        if (!im->data)
            return geo_fail_oom();
        memcpy(im->data, b->data, (size_t)b->size);
        im->size = (size_t)b->size;
        im->buffer_view = view;
    }
    return GEO_OK;
}

geo_status geo_gltf_read_images(geo_gltf_ctx *c, geo_scene *scene)
{
    json_t *arr;
    uint32_t n;
    geo_status s = geo_gltf_top_array(c, "images", &arr, &n);
    if (!s)
        s = geo_gltf_alloc_array(c, n, sizeof *scene->images, "images", (void **)&scene->images);
    if (s)
        return s;
    scene->image_count = n;
    for (uint32_t i = 0; i < n; i++)
        scene->images[i].buffer_view = GEO_SCENE_NONE;
    for (uint32_t i = 0; i < n && !s; i++)
        s = read_image(c, json_array_get(arr, i), i, &scene->images[i]);
    return s;
}

geo_status geo_gltf_read_samplers(geo_gltf_ctx *c, geo_scene *scene)
{
    json_t *arr;
    uint32_t n;
    geo_status s = geo_gltf_top_array(c, "samplers", &arr, &n);
    if (!s)
        s = geo_gltf_alloc_array(c, n, sizeof *scene->samplers, "samplers", (void **)&scene->samplers);
    if (s)
        return s;
    scene->sampler_count = n;
    for (uint32_t i = 0; i < n && !s; i++) {
        json_t *obj = json_array_get(arr, i);
        geo_scene_sampler *sm = &scene->samplers[i];
        char path[64];
        snprintf(path, sizeof path, "samplers[%u]", i);
        const char *name;
        uint64_t mag = 0, min = 0, ws = 10497, wt = 10497;
        s = geo_gltf_get_string(c, obj, "name", path, &name);
        if (!s)
            s = geo_gltf_get_uint(c, obj, "magFilter", path, false, INT32_MAX, &mag);
        if (!s)
            s = geo_gltf_get_uint(c, obj, "minFilter", path, false, INT32_MAX, &min);
        if (!s)
            s = geo_gltf_get_uint(c, obj, "wrapS", path, false, INT32_MAX, &ws);
        if (!s)
            s = geo_gltf_get_uint(c, obj, "wrapT", path, false, INT32_MAX, &wt);
        if (!s)
            s = geo_gltf_strdup(c, name, &sm->name);
        sm->mag_filter = mag ? (int32_t)mag : GEO_SCENE_NONE;
        sm->min_filter = min ? (int32_t)min : GEO_SCENE_NONE;
        sm->wrap_s = (int32_t)ws;
        sm->wrap_t = (int32_t)wt;
    }
    return s;
}

geo_status geo_gltf_read_textures(geo_gltf_ctx *c, geo_scene *scene)
{
    json_t *arr;
    uint32_t n;
    geo_status s = geo_gltf_top_array(c, "textures", &arr, &n);
    if (!s)
        s = geo_gltf_alloc_array(c, n, sizeof *scene->textures, "textures", (void **)&scene->textures);
    if (s)
        return s;
    scene->texture_count = n;
    for (uint32_t i = 0; i < n && !s; i++) {
        json_t *obj = json_array_get(arr, i);
        geo_scene_texture *t = &scene->textures[i];
        char path[64];
        snprintf(path, sizeof path, "textures[%u]", i);
        const char *name;
        s = geo_gltf_get_string(c, obj, "name", path, &name);
        if (!s)
            s = geo_gltf_get_index(c, obj, "source", path, scene->image_count, "image", &t->image);
        if (!s)
            s = geo_gltf_get_index(c, obj, "sampler", path, scene->sampler_count, "sampler", &t->sampler);
        if (!s)
            s = geo_gltf_strdup(c, name, &t->name);
    }
    return s;
}

/* A textureInfo object (index, texCoord, scale or strength, transform). */
static geo_status read_texture_ref(geo_gltf_ctx *c, json_t *parent, const char *key, const char *path,
                                   const char *factor, const geo_scene *scene, geo_texture_ref *t)
{
    json_t *obj;
    geo_status s = geo_gltf_get_object(c, parent, key, path, &obj);
    if (s || !obj)
        return s;
    char where[160];
    snprintf(where, sizeof where, "%s.%s", path, key);
    uint64_t texcoord = 0;
    s = factor ? geo_gltf_get_number(c, obj, factor, where, &t->scale) : GEO_OK;
    if (!s)
        s = geo_gltf_get_uint(c, obj, "texCoord", where, false, 255, &texcoord);
    if (!s)
        s = geo_gltf_get_index(c, obj, "index", where, scene->texture_count, "texture", &t->texture);
    if (!s && t->texture < 0)
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "no index");
    t->texcoord = (uint32_t)texcoord;
    json_t *ext = NULL, *tt = NULL;
    if (!s)
        s = geo_gltf_get_object(c, obj, "extensions", where, &ext);
    char ew[180];
    snprintf(ew, sizeof ew, "%s.extensions", where);
    if (!s && ext)
        s = geo_gltf_get_object(c, ext, "KHR_texture_transform", ew, &tt);
    if (!s && tt) {
        char tw[200];
        snprintf(tw, sizeof tw, "%s.extensions.KHR_texture_transform", where);
        t->has_transform = true;
        s = geo_gltf_get_floats(c, tt, "offset", tw, t->offset, 2);
        if (!s)
            s = geo_gltf_get_number(c, tt, "rotation", tw, &t->rotation);
        if (!s)
            s = geo_gltf_get_floats(c, tt, "scale", tw, t->uv_scale, 2);
        if (!s && json_object_get(tt, "texCoord")) {
            s = geo_gltf_get_uint(c, tt, "texCoord", tw, false, 255, &texcoord);
            t->texcoord = (uint32_t)texcoord;
        }
    }
    return s;
}

static geo_status read_material(geo_gltf_ctx *c, json_t *obj, uint32_t index, const geo_scene *scene,
                                geo_scene_material *m)
{
    char path[64];
    snprintf(path, sizeof path, "materials[%u]", index);
    const char *name, *alpha;
    json_t *pbr, *ext;
    geo_status s = geo_gltf_get_string(c, obj, "name", path, &name);
    if (!s)
        s = geo_gltf_strdup(c, name, &m->name);
    if (!s)
        s = geo_gltf_get_object(c, obj, "pbrMetallicRoughness", path, &pbr);
    if (!s && pbr) {
        char where[96];
        snprintf(where, sizeof where, "%s.pbrMetallicRoughness", path);
        s = geo_gltf_get_floats(c, pbr, "baseColorFactor", where, m->base_color, 4);
        if (!s)
            s = read_texture_ref(c, pbr, "baseColorTexture", where, NULL, scene, &m->base_color_texture);
        if (!s)
            s = geo_gltf_get_number(c, pbr, "metallicFactor", where, &m->metallic);
        if (!s)
            s = geo_gltf_get_number(c, pbr, "roughnessFactor", where, &m->roughness);
        if (!s)
            s = read_texture_ref(c, pbr, "metallicRoughnessTexture", where, NULL, scene,
                                 &m->metallic_roughness_texture);
    }
    if (!s)
        s = read_texture_ref(c, obj, "normalTexture", path, "scale", scene, &m->normal_texture);
    if (!s)
        s = read_texture_ref(c, obj, "occlusionTexture", path, "strength", scene, &m->occlusion_texture);
    if (!s)
        s = read_texture_ref(c, obj, "emissiveTexture", path, NULL, scene, &m->emissive_texture);
    if (!s)
        s = geo_gltf_get_floats(c, obj, "emissiveFactor", path, m->emissive, 3);
    if (!s)
        s = geo_gltf_get_string(c, obj, "alphaMode", path, &alpha);
    if (!s && alpha) {
        if (strcmp(alpha, "OPAQUE") == 0)
            m->alpha_mode = GEO_ALPHA_OPAQUE;
        else if (strcmp(alpha, "MASK") == 0)
            m->alpha_mode = GEO_ALPHA_MASK;
        else if (strcmp(alpha, "BLEND") == 0)
            m->alpha_mode = GEO_ALPHA_BLEND;
        else
            s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "alphaMode '%.32s' (expected OPAQUE, MASK or BLEND)",
                              alpha);
    }
    if (!s)
        s = geo_gltf_get_number(c, obj, "alphaCutoff", path, &m->alpha_cutoff);
    if (!s)
        s = geo_gltf_get_bool(c, obj, "doubleSided", path, &m->double_sided);
    if (!s)
        s = geo_gltf_get_object(c, obj, "extensions", path, &ext);
    if (!s && ext)
        m->unlit = json_object_get(ext, "KHR_materials_unlit") != NULL;
    return s;
}

geo_status geo_gltf_read_materials(geo_gltf_ctx *c, geo_scene *scene)
{
    json_t *arr;
    uint32_t n;
    geo_status s = geo_gltf_top_array(c, "materials", &arr, &n);
    if (!s)
        s = geo_gltf_alloc_array(c, n, sizeof *scene->materials, "materials", (void **)&scene->materials);
    if (s)
        return s;
    scene->material_count = n;
    for (uint32_t i = 0; i < n; i++)
        geo_scene_material_init(&scene->materials[i]);
    for (uint32_t i = 0; i < n && !s; i++)
        s = read_material(c, json_array_get(arr, i), i, scene, &scene->materials[i]);
    return s;
}
