/* geo_scene_flatten: every primitive a scene's nodes instance, in one mesh
 * with world transforms applied (§7.11 for the normals, through
 * geo_mesh_transform) and each face keeping its primitive's material. */
#define _POSIX_C_SOURCE 200809L
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "geo/scene.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/mesh_storage.h"

typedef struct pending {
    uint32_t node;
    double world[16];
} pending;

static void mul(const double a[16], const double b[16], double out[16])
{
    for (int col = 0; col < 4; col++)
        for (int row = 0; row < 4; row++) {
            double sum = 0;
            for (int k = 0; k < 4; k++)
                sum += a[k * 4 + row] * b[col * 4 + k];
            out[col * 4 + row] = sum;
        }
}

static bool is_identity(const double m[16])
{
    for (int i = 0; i < 16; i++)
        if (m[i] != (i % 5 == 0 ? 1.0 : 0.0))
            return false;
    return true;
}

/* The image file a texture reference names, for the OBJ-style map fields. */
static char *texture_file(const geo_scene *scene, const geo_texture_ref *ref)
{
    if (ref->texture < 0 || (uint32_t)ref->texture >= scene->texture_count)
        return NULL;
    int32_t image = scene->textures[ref->texture].image;
    if (image < 0 || (uint32_t)image >= scene->image_count)
        return NULL;
    const geo_scene_image *im = &scene->images[image];
    if (im->uri)
        return im->uri;
    /* Embedded bytes have no file; a name that is an image file's (as
     * libgeo's .glb writer gives them) still names the texture. */
    size_t n = im->name ? strlen(im->name) : 0;
    if (im->data && n > 4 && (strcasecmp(im->name + n - 4, ".png") == 0 || strcasecmp(im->name + n - 4, ".jpg") == 0 ||
                              (n > 5 && strcasecmp(im->name + n - 5, ".jpeg") == 0)))
        return im->name;
    return NULL;
}

/* The scene's materials as the mesh's (OBJ's subset); names made unique,
 * since OBJ's usemtl refers to materials by name. */
static geo_status add_materials(const geo_scene *scene, geo_mesh *out)
{
    for (uint32_t i = 0; i < scene->material_count; i++) {
        const geo_scene_material *sm = &scene->materials[i];
        char name[96];
        bool unique = sm->name && sm->name[0] && strlen(sm->name) < 64;
        for (uint32_t j = 0; unique && j < i; j++)
            unique = !scene->materials[j].name || strcmp(scene->materials[j].name, sm->name) != 0;
        if (unique)
            snprintf(name, sizeof name, "%s", sm->name);
        else
            snprintf(name, sizeof name, "material_%u", i);
        geo_material m;
        geo_material_init(&m);
        m.name = name;
        for (int k = 0; k < 3; k++) {
            m.diffuse[k] = sm->base_color[k];
            m.emissive[k] = sm->emissive[k];
        }
        m.opacity = sm->base_color[3];
        m.map_diffuse = texture_file(scene, &sm->base_color_texture);
        m.map_bump = texture_file(scene, &sm->normal_texture);
        geo_status s = geo_mesh_add_material(out, &m, NULL);
        if (s)
            return s;
    }
    return scene->material_count ? geo_mesh_enable_face_materials(out) : GEO_OK;
}

/* Appends one primitive under `world`: faces through geo_mesh_append, lines
 * and points after it with the same vertex offset. */
/* The faces, lines and points of a primitive whose vertices an earlier
 * primitive of the same instance appended from v0 on. */
static geo_status add_shared(const geo_scene *scene, const geo_scene_primitive *p, uint32_t v0, geo_mesh *out)
{
    const geo_mesh *m = p->mesh;
    if (v0 > UINT32_MAX - m->vertex_count || v0 + m->vertex_count > out->vertex_count)
        return geo_fail(GEO_ERR_INVALID_DATA, "primitive shares vertices it does not have");
    uint32_t f0 = out->face_count;
    geo_status s = GEO_OK;
    for (uint32_t f = 0; f < m->face_count && !s; f++) {
        uint32_t n = geo_mesh_face_size(m, f), corners[3];
        const uint32_t *c = geo_mesh_face(m, f);
        if (n != 3)
            return geo_fail(GEO_ERR_INVALID_DATA, "primitive face of %u corners", n);
        for (int k = 0; k < 3; k++)
            corners[k] = c[k] + v0;
        s = geo_mesh_add_face(out, corners, 3);
    }
    if (!s && out->face_materials) {
        uint32_t id = p->material >= 0 && (uint32_t)p->material < scene->material_count ? (uint32_t)p->material
                                                                                        : GEO_NO_MATERIAL;
        for (uint32_t f = f0; f < out->face_count; f++)
            out->face_materials[f] = id;
    }
    for (uint32_t l = 0; l < m->line_count && !s; l++) {
        uint32_t begin = m->line_offsets[l], n = m->line_offsets[l + 1] - begin;
        uint32_t *line = geo_alloc_array(out->allocator, n, sizeof *line);
        if (!line)
            return geo_fail_oom();
        for (uint32_t i = 0; i < n; i++)
            line[i] = m->line_indices[begin + i] + v0;
        s = geo_mesh_add_line(out, line, n);
        geo_free_array(out->allocator, line, n, sizeof *line);
    }
    for (uint32_t i = 0; i < m->point_count && !s; i++)
        s = geo_mesh_add_point(out, m->point_indices[i] + v0);
    return s;
}

static geo_status add_primitive(const geo_scene *scene, const geo_scene_primitive *p, const double world[16],
                                geo_mesh *out)
{
    if (!p->mesh || p->mesh->vertex_count == 0)
        return GEO_OK;
    geo_mesh *copy;
    geo_status s = geo_mesh_copy(p->mesh, &copy);
    if (s)
        return s;
    if (!is_identity(world)) {
        float m[16];
        for (int i = 0; i < 16; i++)
            m[i] = (float)world[i];
        s = geo_mesh_transform(copy, m);
        if (s) {
            /* the matrix was checked: what fails is a vertex leaving the float range */
            char message[400];
            snprintf(message, sizeof message, "%s", geo_last_error());
            s = geo_fail(GEO_ERR_INVALID_DATA, "%s", message);
        }
    }
    uint32_t v0 = out->vertex_count, f0 = out->face_count;
    if (!s)
        s = geo_mesh_append(out, copy);
    if (!s && out->face_materials) {
        uint32_t id = p->material >= 0 && (uint32_t)p->material < scene->material_count ? (uint32_t)p->material
                                                                                        : GEO_NO_MATERIAL;
        for (uint32_t f = f0; f < out->face_count; f++)
            out->face_materials[f] = id;
    }
    for (uint32_t l = 0; l < copy->line_count && !s; l++) {
        uint32_t begin = copy->line_offsets[l], n = copy->line_offsets[l + 1] - begin;
        for (uint32_t i = 0; i < n; i++)
            copy->line_indices[begin + i] += v0;
        s = geo_mesh_add_line(out, copy->line_indices + begin, n);
    }
    for (uint32_t i = 0; i < copy->point_count && !s; i++)
        s = geo_mesh_add_point(out, copy->point_indices[i] + v0);
    geo_mesh_destroy(copy);
    return s;
}

/* Whether two primitives' vertex arrays hold the same bits, so one copy
 * serves both (a hint that lied would otherwise move faces to wrong vertices). */
static bool same_vertices(const geo_mesh *a, const geo_mesh *b)
{
    if (!a || !b || a->vertex_count != b->vertex_count || geo_mesh_attributes(a) != geo_mesh_attributes(b))
        return false;
    size_t n = a->vertex_count;
    return memcmp(a->positions, b->positions, n * 12) == 0 && (!a->normals || !memcmp(a->normals, b->normals, n * 12)) &&
           (!a->uvs || !memcmp(a->uvs, b->uvs, n * 8)) && (!a->colors || !memcmp(a->colors, b->colors, n * 16));
}

/* A mesh's primitives under one transform; a primitive that shares an
 * earlier one's vertices (vertex_source) adds only its elements. */
static geo_status add_mesh(const geo_scene *scene, const geo_scene_mesh *mesh, const double world[16], geo_mesh *out)
{
    uint32_t *first = geo_alloc_array(out->allocator, mesh->primitive_count, sizeof *first);
    if (!first)
        return geo_fail_oom();
    geo_status s = GEO_OK;
    /* first[p]: where primitive p's own vertices start, UINT32_MAX when it shared another's */
    for (uint32_t p = 0; p < mesh->primitive_count && !s; p++) {
        const geo_scene_primitive *pr = &mesh->primitives[p];
        int32_t src = pr->vertex_source;
        if (src >= 0 && (uint32_t)src < p && first[src] != UINT32_MAX &&
            same_vertices(mesh->primitives[src].mesh, pr->mesh)) {
            first[p] = UINT32_MAX;
            s = add_shared(scene, pr, first[src], out);
        } else {
            first[p] = out->vertex_count;
            s = add_primitive(scene, pr, world, out);
        }
    }
    geo_free_array(out->allocator, first, mesh->primitive_count, sizeof *first);
    return s;
}

static geo_status add_node(const geo_scene *scene, uint32_t index, const double world[16], geo_mesh *out)
{
    const geo_scene_node *node = &scene->nodes[index];
    if (node->mesh < 0 || (uint32_t)node->mesh >= scene->mesh_count)
        return GEO_OK;
    for (int i = 0; i < 16; i++)
        if (!(fabs(world[i]) <= FLT_MAX))
            return geo_fail(GEO_ERR_INVALID_DATA, "nodes[%u]: world matrix element %d is not a finite float", index,
                            i);
    const geo_scene_mesh *mesh = &scene->meshes[node->mesh];
    const char *group = node->name && node->name[0] ? node->name : mesh->name;
    geo_status s = group && group[0] ? geo_mesh_begin_group(out, group) : GEO_OK;
    s = s ? s : add_mesh(scene, mesh, world, out);
    if (s == GEO_ERR_INVALID_DATA) {
        char message[400];
        snprintf(message, sizeof message, "%s", geo_last_error());
        return geo_fail(s, "nodes[%u]: %s", index, message);
    }
    return s;
}

/* Depth first from the roots with an explicit stack: depth is bounded only
 * by the node count, which the file chooses. */
static geo_status add_roots(const geo_scene *scene, const uint32_t *roots, uint32_t root_count, geo_mesh *out)
{
    const geo_allocator *a = scene->allocator;
    uint64_t capacity = (uint64_t)root_count + scene->node_count + 1, used = 0;
    pending *stack = geo_alloc_array(a, capacity, sizeof *stack);
    if (!stack)
        return geo_fail_oom();
    geo_status s = GEO_OK;
    for (uint32_t r = root_count; r-- > 0;) {
        stack[used].node = roots[r];
        for (int i = 0; i < 16; i++)
            stack[used].world[i] = i % 5 == 0 ? 1.0 : 0.0;
        used++;
    }
    while (used && !s) {
        pending top = stack[--used];
        if (top.node >= scene->node_count) {
            s = geo_fail(GEO_ERR_INVALID_DATA, "scene: node %u out of range (%u nodes)", top.node, scene->node_count);
            break;
        }
        const geo_scene_node *node = &scene->nodes[top.node];
        double local[16], world[16];
        geo_scene_node_matrix(node, local);
        mul(top.world, local, world);
        s = add_node(scene, top.node, world, out);
        if (s)
            break;
        if (used + node->child_count > capacity) {
            /* Only a node graph that is not a forest gets here (a read
             * scene never is one): refuse instead of growing forever. */
            s = geo_fail(GEO_ERR_INVALID_DATA, "nodes[%u]: the node graph is not a forest (cycle or shared child)",
                         top.node);
            break;
        }
        for (uint32_t c = node->child_count; c-- > 0;) {
            stack[used].node = node->children[c];
            memcpy(stack[used].world, world, sizeof world);
            used++;
        }
    }
    geo_free_array(a, stack, capacity, sizeof *stack);
    return s;
}

geo_status geo_scene_flatten(const geo_scene *scene, int32_t scene_index, geo_mesh **out)
{
    if (scene_index != GEO_SCENE_NONE && (scene_index < 0 || (uint32_t)scene_index >= scene->scene_count))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "scene %d out of range (%u scenes)", scene_index,
                        scene->scene_count);
    if (scene_index == GEO_SCENE_NONE)
        scene_index = scene->default_scene >= 0 && (uint32_t)scene->default_scene < scene->scene_count
                          ? scene->default_scene
                          : scene->scene_count ? 0 : GEO_SCENE_NONE;
    geo_mesh *mesh;
    geo_status s = geo_mesh_create(scene->allocator, &mesh);
    if (s)
        return s;
    s = add_materials(scene, mesh);
    if (!s && scene_index != GEO_SCENE_NONE) {
        const geo_scene_root *root = &scene->scenes[scene_index];
        s = add_roots(scene, root->nodes, root->node_count, mesh);
    } else if (!s && scene->node_count) {
        /* No scene: every node that is no one's child is a root. */
        bool *child = geo_alloc_zeroed(scene->allocator, scene->node_count);
        uint32_t *roots = geo_alloc_array(scene->allocator, scene->node_count, sizeof *roots);
        uint32_t root_count = 0;
        if (!child || !roots)
            s = geo_fail_oom();
        for (uint32_t n = 0; n < scene->node_count && !s; n++)
            for (uint32_t c = 0; c < scene->nodes[n].child_count; c++)
                if (scene->nodes[n].children[c] < scene->node_count)
                    child[scene->nodes[n].children[c]] = true;
        for (uint32_t n = 0; n < scene->node_count && !s; n++)
            if (!child[n])
                roots[root_count++] = n;
        if (!s)
            s = add_roots(scene, roots, root_count, mesh);
        geo_free(scene->allocator, child, scene->node_count);
        geo_free_array(scene->allocator, roots, scene->node_count, sizeof *roots);
    } else if (!s) {
        static const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
        for (uint32_t m = 0; m < scene->mesh_count && !s; m++)
            s = add_mesh(scene, &scene->meshes[m], identity, mesh);
    }
    if (s) {
        geo_mesh_destroy(mesh);
        return s;
    }
    *out = mesh;
    return GEO_OK;
}
