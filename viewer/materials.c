/* Renderer materials from OBJ/MTL and glTF (book §7, §10); see materials.h. */
#define _POSIX_C_SOURCE 200809L
#include "materials.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PATH_BYTES 4096

float geo_render_srgb_encode(float c)
{
    if (!(c > 0.0f))
        return 0.0f;
    if (c >= 1.0f)
        return 1.0f;
    return c <= 0.0031308f ? 12.92f * c : 1.055f * powf(c, 1.0f / 2.4f) - 0.055f;
}

static void warnf(geo_render_warning_fn warn, void *user, const char *format, ...) GEO_PRINTF(3, 4);

static void warnf(geo_render_warning_fn warn, void *user, const char *format, ...)
{
    if (!warn)
        return;
    char message[PATH_BYTES + 512];
    va_list args;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    warn(user, message);
}

/* Decoded images, found again by key (a resolved path, or "#N" for glTF image N). */
typedef struct image_cache {
    geo_render_material_set *set;
    char **keys;
    geo_image_info *info;
    bool *failed;
} image_cache;

static geo_status cache_grow(image_cache *c)
{
    geo_render_material_set *s = c->set;
    uint32_t n = s->image_count + 1;
    geo_image **images = realloc(s->images, n * sizeof *images);
    if (images)
        s->images = images;
    char **keys = realloc(c->keys, n * sizeof *keys);
    if (keys)
        c->keys = keys;
    geo_image_info *info = realloc(c->info, n * sizeof *info);
    if (info)
        c->info = info;
    bool *failed = realloc(c->failed, n * sizeof *failed);
    if (failed)
        c->failed = failed;
    if (!images || !keys || !info || !failed)
        return geo_fail_oom();
    return GEO_OK;
}

/* Index of the cached entry for `key`, or -1. */
static int cache_find(const image_cache *c, const char *key)
{
    for (uint32_t i = 0; i < c->set->image_count; i++)
        if (strcmp(c->keys[i], key) == 0)
            return (int)i;
    return -1;
}

static geo_status cache_add(image_cache *c, const char *key, geo_image *im, const geo_image_info *info, int *index)
{
    geo_status s = cache_grow(c);
    char *k = s ? NULL : strdup(key);
    if (s || !k) {
        geo_image_destroy(im);
        return s ? s : geo_fail_oom();
    }
    uint32_t i = c->set->image_count++;
    c->set->images[i] = im;
    c->keys[i] = k;
    c->failed[i] = im == NULL;
    if (info)
        c->info[i] = *info;
    else
        memset(&c->info[i], 0, sizeof c->info[i]);
    *index = (int)i;
    return GEO_OK;
}

/* The image for a file, decoded once; -1 (after a warning) when it cannot be. */
/* `checker`: the material draws the fallback checker without the image
 * (a base colour texture), else it is drawn without it (the other maps). */
static geo_status image_from_file(image_cache *c, const char *path, const char *what, bool checker, uint64_t limit,
                                  geo_render_warning_fn warn, void *user, int *index)
{
    *index = cache_find(c, path);
    if (*index >= 0) {
        if (c->failed[*index])
            *index = -1;
        return GEO_OK;
    }
    geo_image_decode_options o = geo_image_decode_options_default();
    o.memory_limit = limit;
    geo_image *im = NULL;
    geo_image_info info;
    geo_status s = geo_image_decode_file(path, &o, &im, &info);
    if (s == GEO_ERR_OUT_OF_MEMORY)
        return s;
    if (s)
        warnf(warn, user, "%s: texture not loaded, drawn %s: %s", what, checker ? "as a magenta checker" : "without it",
              geo_last_error());
    s = cache_add(c, path, s ? NULL : im, s ? NULL : &info, index);
    if (!s && c->failed[*index])
        *index = -1;
    return s;
}

static void use_image(geo_render_material_set *set, const image_cache *c, int index, geo_render_material *m)
{
    if (index < 0) {
        m->texture_missing = true;
        set->missing++;
        return;
    }
    m->texture = set->images[index];
    m->texture_srgb = c->info[index].srgb;
    set->textures++;
}

/* An MTL bump map is usually a grey height map, sometimes a normal map
 * (blue-dominant): the image decides. */
static bool is_height_map(const geo_image *im)
{
    uint64_t grey = 0, n = 0;
    for (uint32_t y = 0; y < im->height; y += 1 + im->height / 64)
        for (uint32_t x = 0; x < im->width; x += 1 + im->width / 64, n++) {
            const unsigned char *p = (const unsigned char *)im->data + (size_t)y * im->stride + 4 * (size_t)x;
            grey += abs(p[0] - p[1]) <= 8 && abs(p[1] - p[2]) <= 8;
        }
    return grey * 10 >= n * 9;
}

static geo_status obj_materials(const geo_mesh *mesh, const char *model, image_cache *c, uint64_t limit,
                                geo_render_warning_fn warn, void *user)
{
    geo_render_material_set *set = c->set;
    for (uint32_t i = 0; i < mesh->material_count; i++) {
        const geo_material *mm = &mesh->materials[i];
        geo_render_material *m = &set->materials[i];
        bool finite = isfinite(mm->opacity);
        for (int k = 0; k < 3; k++) {
            finite = finite && isfinite(mm->diffuse[k]);
            m->color[k] = isfinite(mm->diffuse[k]) ? mm->diffuse[k] : 1.0f;
        }
        m->color[3] = isfinite(mm->opacity) ? mm->opacity : 1.0f;
        if (!finite)
            warnf(warn, user, "material '%s': Kd or d is not a finite number; drawn as 1", mm->name ? mm->name : "?");
        /* The book's Blinn-Phong highlight (§7): Ks and the exponent Ns. */
        bool ks_finite = isfinite(mm->specular[0]) && isfinite(mm->specular[1]) && isfinite(mm->specular[2]) &&
                         isfinite(mm->shininess);
        m->has_specular = true;
        for (int k = 0; k < 3; k++)
            m->specular[k] = ks_finite ? mm->specular[k] : 0.0f;
        m->shininess = ks_finite ? mm->shininess : 1.0f;
        if (!ks_finite)
            warnf(warn, user, "material '%s': Ks or Ns is not a finite number; drawn without a highlight",
                  mm->name ? mm->name : "?");
        /* MTL has no alpha mode: a dissolve (d, or 1 - Tr) below 1 blends. */
        if (m->color[3] < 1.0f)
            m->alpha_mode = GEO_RENDER_ALPHA_BLEND;
        char path[PATH_BYTES], what[PATH_BYTES + 128];
        if (mm->map_bump) {
            geo_texture_file(model, mm->map_bump, false, path, sizeof path);
            snprintf(what, sizeof what, "material '%s' map_Bump %s", mm->name ? mm->name : "?",
                     mm->map_bump);
            int index;
            geo_status s = image_from_file(c, path, what, false, limit, warn, user, &index);
            if (s)
                return s;
            if (index >= 0) {
                m->normal_map = set->images[index];
                m->normal_is_height = is_height_map(m->normal_map);
                /* MTL's -bm multiplier is not kept: the full range of a
                 * height map rises 1/64 of the map's width. */
                if (m->normal_is_height)
                    m->normal_scale = (float)m->normal_map->width / 64.0f;
            }
        }
        if (!mm->map_diffuse)
            continue;
        geo_texture_file(model, mm->map_diffuse, false, path, sizeof path);
        snprintf(what, sizeof what, "material '%s' map_Kd %s", mm->name ? mm->name : "?", mm->map_diffuse);
        int index;
        geo_status s = image_from_file(c, path, what, true, limit, warn, user, &index);
        if (s)
            return s;
        use_image(set, c, index, m);
    }
    return GEO_OK;
}

static geo_status gltf_image(const geo_scene *scene, int32_t image, const char *model, image_cache *c, bool checker,
                             uint64_t limit, geo_render_warning_fn warn, void *user, int *index)
{
    const geo_scene_image *im = &scene->images[image];
    if (!im->data && im->uri) {
        char path[PATH_BYTES], what[PATH_BYTES + 64];
        geo_texture_file(model, im->uri, true, path, sizeof path);
        snprintf(what, sizeof what, "images[%d] %s", (int)image, im->uri);
        return image_from_file(c, path, what, checker, limit, warn, user, index);
    }
    char key[32];
    snprintf(key, sizeof key, "#%d", (int)image);
    *index = cache_find(c, key);
    if (*index >= 0) {
        if (c->failed[*index])
            *index = -1;
        return GEO_OK;
    }
    geo_image_decode_options o = geo_image_decode_options_default();
    o.memory_limit = limit;
    geo_image *decoded = NULL;
    geo_image_info info;
    char name[64];
    snprintf(name, sizeof name, "images[%d]", (int)image);
    geo_status s = im->data ? geo_image_decode(im->data, im->size, name, &o, &decoded, &info)
                            : geo_fail(GEO_ERR_INVALID_DATA, "%s: no data and no uri", name);
    if (s == GEO_ERR_OUT_OF_MEMORY)
        return s;
    if (s)
        warnf(warn, user, "texture not loaded, drawn %s: %s", checker ? "as a magenta checker" : "without it",
              geo_last_error());
    s = cache_add(c, key, s ? NULL : decoded, s ? NULL : &info, index);
    if (!s && c->failed[*index])
        *index = -1;
    return s;
}

/* The image of a texture reference, or NULL (after a warning when it is named but not loaded). */
static geo_status gltf_ref_image(const geo_scene *scene, const geo_texture_ref *ref, const char *what, uint32_t i,
                                 const char *model, image_cache *c, uint64_t limit, geo_render_warning_fn warn,
                                 void *user, const geo_image **out)
{
    *out = NULL;
    int32_t t = ref->texture;
    if (t < 0 || (uint32_t)t >= scene->texture_count)
        return GEO_OK;
    int32_t image = scene->textures[t].image;
    if (image < 0 || (uint32_t)image >= scene->image_count) {
        warnf(warn, user, "materials[%u]: %s textures[%d] has no image; drawn without it", i, what, (int)t);
        return GEO_OK;
    }
    int index;
    geo_status s = gltf_image(scene, image, model, c, false, limit, warn, user, &index);
    if (!s && index >= 0)
        *out = c->set->images[index];
    return s;
}

static float finite_or(float v, float fallback, bool *ok)
{
    if (isfinite(v))
        return v;
    *ok = false;
    return fallback;
}

/* Metallic-roughness factors and textures, emissive and occlusion. */
static geo_status pbr_factors(const geo_scene *scene, const geo_scene_material *sm, uint32_t i, const char *model,
                              image_cache *c, uint64_t limit, geo_render_warning_fn warn, void *user,
                              geo_render_material *m)
{
    m->pbr = !sm->unlit;
    bool ok = true;
    m->metallic = finite_or(sm->metallic, 1.0f, &ok);
    m->roughness = finite_or(sm->roughness, 1.0f, &ok);
    if (!ok)
        warnf(warn, user, "materials[%u]: metallicFactor or roughnessFactor is not finite; 1 is used", i);
    ok = true;
    for (int k = 0; k < 3; k++)
        m->emissive[k] = finite_or(sm->emissive[k], 0.0f, &ok);
    if (!ok)
        warnf(warn, user, "materials[%u]: emissiveFactor is not finite; 0 is used", i);
    ok = true;
    m->occlusion_strength = finite_or(sm->occlusion_texture.scale, 1.0f, &ok);
    if (!ok)
        warnf(warn, user, "materials[%u]: occlusionTexture strength is not finite; 1 is used", i);
    geo_status s = gltf_ref_image(scene, &sm->metallic_roughness_texture, "metallicRoughnessTexture", i, model, c,
                                  limit, warn, user, &m->metallic_roughness);
    if (!s)
        s = gltf_ref_image(scene, &sm->occlusion_texture, "occlusionTexture", i, model, c, limit, warn, user,
                           &m->occlusion);
    if (!s)
        s = gltf_ref_image(scene, &sm->emissive_texture, "emissiveTexture", i, model, c, limit, warn, user,
                           &m->emissive_texture);
    if (!s)
        s = gltf_ref_image(scene, &sm->normal_texture, "normalTexture", i, model, c, limit, warn, user,
                           &m->normal_map);
    ok = true;
    m->normal_scale = finite_or(sm->normal_texture.scale, 1.0f, &ok);
    if (!ok)
        warnf(warn, user, "materials[%u]: normalTexture scale is not finite; 1 is used", i);
    return s;
}

static geo_status gltf_materials(const geo_scene *scene, const char *model, image_cache *c, uint64_t limit,
                                 geo_render_warning_fn warn, void *user)
{
    geo_render_material_set *set = c->set;
    for (uint32_t i = 0; i < scene->material_count && i < set->count; i++) {
        const geo_scene_material *sm = &scene->materials[i];
        geo_render_material *m = &set->materials[i];
        m->uv_origin_top = true;
        /* baseColorFactor is linear; the renderer shades in display space */
        bool finite = true;
        for (int k = 0; k < 4; k++)
            finite = finite && isfinite(sm->base_color[k]);
        for (int k = 0; k < 3; k++)
            m->color[k] = isfinite(sm->base_color[k]) ? geo_render_srgb_encode(sm->base_color[k]) : 1.0f;
        m->color[3] = isfinite(sm->base_color[3]) ? sm->base_color[3] : 1.0f;
        if (!finite)
            warnf(warn, user, "materials[%u]: baseColorFactor is not finite; drawn as 1", i);
        m->alpha_mode = sm->alpha_mode == GEO_ALPHA_MASK    ? GEO_RENDER_ALPHA_MASK
                        : sm->alpha_mode == GEO_ALPHA_BLEND ? GEO_RENDER_ALPHA_BLEND
                                                            : GEO_RENDER_ALPHA_OPAQUE;
        m->alpha_cutoff = sm->alpha_cutoff;
        if (!isfinite(sm->alpha_cutoff)) {
            warnf(warn, user, "materials[%u]: alphaCutoff is not finite; 0.5 is used", i);
            m->alpha_cutoff = 0.5f;
        }
        m->double_sided = sm->double_sided;
        m->unlit = sm->unlit;
        geo_status ps = pbr_factors(scene, sm, i, model, c, limit, warn, user, m);
        if (ps)
            return ps;
        int32_t t = sm->base_color_texture.texture;
        if (t < 0 || (uint32_t)t >= scene->texture_count)
            continue;
        const geo_scene_texture *tex = &scene->textures[t];
        const geo_texture_ref *ref = &sm->base_color_texture;
        if (ref->has_transform) {
            /* KHR_texture_transform: translation * rotation * scale. The
             * rotation turns the UVs clockwise in (u, v) (u' = cos u + sin v),
             * as the extension's TextureTransformTest model (assimp-testmodels)
             * checks: its arrow points at the green marker, not the red. */
            float c = cosf(ref->rotation), sn = sinf(ref->rotation);
            m->has_uv_transform = true;
            const float u[6] = {c * ref->uv_scale[0], sn * ref->uv_scale[1], ref->offset[0],
                                -sn * ref->uv_scale[0], c * ref->uv_scale[1], ref->offset[1]};
            memcpy(m->uv_transform, u, sizeof u);
        }
        if (sm->base_color_texture.texcoord != 0)
            warnf(warn, user, "materials[%u]: baseColorTexture uses TEXCOORD_%u; drawn with TEXCOORD_0", i,
                  sm->base_color_texture.texcoord);
        if (tex->sampler >= 0 && (uint32_t)tex->sampler < scene->sampler_count) {
            const geo_scene_sampler *sp = &scene->samplers[tex->sampler];
            m->wrap_s = sp->wrap_s;
            m->wrap_t = sp->wrap_t;
            m->mag_filter = sp->mag_filter > 0 ? sp->mag_filter : 0;
            m->min_filter = sp->min_filter > 0 ? sp->min_filter : 0;
        }
        if (tex->image < 0 || (uint32_t)tex->image >= scene->image_count) {
            warnf(warn, user, "materials[%u]: textures[%d] has no image; drawn as a magenta checker", i, (int)t);
            m->texture_missing = true;
            set->missing++;
            continue;
        }
        int index;
        geo_status s = gltf_image(scene, tex->image, model, c, true, limit, warn, user, &index);
        if (s)
            return s;
        use_image(set, c, index, m);
    }
    return GEO_OK;
}

geo_status geo_render_materials_load(const geo_mesh *mesh, const char *source_path, const geo_scene *scene,
                                     const char *default_texture, uint64_t memory_limit, geo_render_warning_fn warn,
                                     void *user, geo_render_material_set *out)
{
    memset(out, 0, sizeof *out);
    uint32_t count = mesh->material_count + (default_texture ? 1u : 0u);
    if (count == 0)
        return GEO_OK;
    out->materials = calloc(count, sizeof *out->materials);
    if (!out->materials)
        return geo_fail_oom();
    out->count = count;
    for (uint32_t i = 0; i < count; i++)
        geo_render_material_init(&out->materials[i]);
    image_cache c = {out, NULL, NULL, NULL};
    geo_status s = scene ? gltf_materials(scene, source_path, &c, memory_limit, warn, user)
                         : obj_materials(mesh, source_path, &c, memory_limit, warn, user);
    if (!s && default_texture) {
        geo_render_material *m = &out->materials[count - 1];
        m->uv_origin_top = scene != NULL;
        char what[PATH_BYTES + 16];
        snprintf(what, sizeof what, "--texture %s", default_texture);
        int index;
        s = image_from_file(&c, default_texture, what, true, memory_limit, warn, user, &index);
        if (!s)
            use_image(out, &c, index, m);
    }
    for (uint32_t i = 0; i < out->image_count; i++)
        free(c.keys[i]);
    free(c.keys);
    free(c.info);
    free(c.failed);
    if (s)
        geo_render_materials_free(out);
    return s;
}

void geo_render_materials_free(geo_render_material_set *set)
{
    for (uint32_t i = 0; i < set->image_count; i++)
        geo_image_destroy(set->images[i]);
    free(set->images);
    free(set->materials);
    memset(set, 0, sizeof *set);
}
