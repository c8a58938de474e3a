/* geo_scene: lifetime, defaults and node transforms. */
#include <math.h>
#include <string.h>

#include "geo/scene.h"
#include "internal/alloc.h"
#include "internal/error.h"

static const char *const primitive_mode_names[] = {"points",    "lines",          "line_loop",   "line_strip",
                                                   "triangles", "triangle_strip", "triangle_fan"};
static const char *const alpha_mode_names[] = {"OPAQUE", "MASK", "BLEND"};

const char *geo_primitive_mode_name(geo_primitive_mode mode)
{
    return (unsigned)mode < GEO_COUNT_OF(primitive_mode_names) ? primitive_mode_names[mode] : "unknown";
}

const char *geo_alpha_mode_name(geo_alpha_mode mode)
{
    return (unsigned)mode < GEO_COUNT_OF(alpha_mode_names) ? alpha_mode_names[mode] : "unknown";
}

geo_status geo_scene_create(const geo_allocator *allocator, geo_scene **out)
{
    geo_scene *scene = geo_alloc_zeroed(allocator, sizeof *scene);
    if (!scene)
        return geo_fail_oom();
    scene->default_scene = GEO_SCENE_NONE;
    scene->allocator = allocator;
    *out = scene;
    return GEO_OK;
}

static void texture_ref_init(geo_texture_ref *t)
{
    memset(t, 0, sizeof *t);
    t->texture = GEO_SCENE_NONE;
    t->scale = 1.0f;
    t->uv_scale[0] = t->uv_scale[1] = 1.0f;
}

void geo_scene_material_init(geo_scene_material *m)
{
    memset(m, 0, sizeof *m);
    for (int k = 0; k < 4; k++)
        m->base_color[k] = 1.0f;
    m->metallic = m->roughness = 1.0f;
    texture_ref_init(&m->base_color_texture);
    texture_ref_init(&m->metallic_roughness_texture);
    texture_ref_init(&m->normal_texture);
    texture_ref_init(&m->occlusion_texture);
    texture_ref_init(&m->emissive_texture);
    m->alpha_mode = GEO_ALPHA_OPAQUE;
    m->alpha_cutoff = 0.5f;
}

void geo_scene_node_init(geo_scene_node *n)
{
    memset(n, 0, sizeof *n);
    n->mesh = GEO_SCENE_NONE;
    for (int i = 0; i < 4; i++)
        n->matrix[i * 5] = 1.0f;
    n->rotation[3] = 1.0f;
    n->scale[0] = n->scale[1] = n->scale[2] = 1.0f;
}

void geo_scene_destroy(geo_scene *scene)
{
    if (!scene)
        return;
    const geo_allocator *a = scene->allocator;
    for (uint32_t i = 0; i < scene->node_count; i++) {
        geo_strfree(a, scene->nodes[i].name);
        geo_free_array(a, scene->nodes[i].children, scene->nodes[i].child_count, sizeof(uint32_t));
    }
    geo_free_array(a, scene->nodes, scene->node_count, sizeof *scene->nodes);
    for (uint32_t i = 0; i < scene->mesh_count; i++) {
        geo_scene_mesh *m = &scene->meshes[i];
        geo_strfree(a, m->name);
        for (uint32_t p = 0; p < m->primitive_count; p++)
            geo_mesh_destroy(m->primitives[p].mesh);
        geo_free_array(a, m->primitives, m->primitive_count, sizeof *m->primitives);
    }
    geo_free_array(a, scene->meshes, scene->mesh_count, sizeof *scene->meshes);
    for (uint32_t i = 0; i < scene->material_count; i++)
        geo_strfree(a, scene->materials[i].name);
    geo_free_array(a, scene->materials, scene->material_count, sizeof *scene->materials);
    for (uint32_t i = 0; i < scene->texture_count; i++)
        geo_strfree(a, scene->textures[i].name);
    geo_free_array(a, scene->textures, scene->texture_count, sizeof *scene->textures);
    for (uint32_t i = 0; i < scene->sampler_count; i++)
        geo_strfree(a, scene->samplers[i].name);
    geo_free_array(a, scene->samplers, scene->sampler_count, sizeof *scene->samplers);
    for (uint32_t i = 0; i < scene->image_count; i++) {
        geo_scene_image *im = &scene->images[i];
        geo_strfree(a, im->name);
        geo_strfree(a, im->uri);
        geo_strfree(a, im->mime_type);
        geo_free(a, im->data, im->size);
    }
    geo_free_array(a, scene->images, scene->image_count, sizeof *scene->images);
    for (uint32_t i = 0; i < scene->scene_count; i++) {
        geo_strfree(a, scene->scenes[i].name);
        geo_free_array(a, scene->scenes[i].nodes, scene->scenes[i].node_count, sizeof(uint32_t));
    }
    geo_free_array(a, scene->scenes, scene->scene_count, sizeof *scene->scenes);
    for (uint32_t i = 0; i < scene->extensions_used_count; i++)
        geo_strfree(a, scene->extensions_used[i]);
    geo_free_array(a, scene->extensions_used, scene->extensions_used_count, sizeof(char *));
    for (uint32_t i = 0; i < scene->extensions_required_count; i++)
        geo_strfree(a, scene->extensions_required[i]);
    geo_free_array(a, scene->extensions_required, scene->extensions_required_count, sizeof(char *));
    geo_strfree(a, scene->generator);
    geo_free(a, scene, sizeof *scene);
}

void geo_scene_node_matrix(const geo_scene_node *node, double out[16])
{
    if (node->has_matrix) {
        for (int i = 0; i < 16; i++)
            out[i] = node->matrix[i];
        return;
    }
    /* glTF: M = T * R * S, R from the unit quaternion (x, y, z, w). */
    double x = node->rotation[0], y = node->rotation[1], z = node->rotation[2], w = node->rotation[3];
    double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                   2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                   2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
    for (int col = 0; col < 3; col++) {
        for (int row = 0; row < 3; row++)
            out[col * 4 + row] = r[col * 3 + row] * node->scale[col];
        out[col * 4 + 3] = 0;
    }
    for (int row = 0; row < 3; row++)
        out[12 + row] = node->translation[row];
    out[15] = 1;
}
