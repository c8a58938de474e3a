/* A geo_mesh written as glTF: the mesh as a one-node scene handed to the
 * scene writer (gltf_write.c), so meshes and scenes share one writer. The
 * node holds one mesh with a TRIANGLES primitive per material in the order
 * materials are first used, then the polylines (LINES) and points (POINTS)
 * as primitives of their own; every primitive shares one set of vertex
 * accessors. Materials map OBJ's subset: Kd and d → baseColorFactor (d < 1
 * → BLEND), Ke → emissive, map_Kd → a base colour texture and map_bump → a
 * normal texture, materials naming the same image sharing one texture.
 * Image URIs are the maps as they are (geo_mesh_write has placed them
 * beside the output), or for a .glb written with a source path the image
 * files' bytes, embedded verbatim. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "geo/scene.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/gltf_io.h"
#include "internal/output.h"
#include "internal/texture_files.h"

geo_status geo_gltf_read_image_file(const geo_allocator *a, const char *file, unsigned char **data, size_t *size)
{
    *data = NULL;
    *size = 0;
    FILE *in = fopen(file, "rb");
    if (!in)
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", file, strerror(errno));
    long n = fseek(in, 0, SEEK_END) == 0 ? ftell(in) : -1;
    if (n < 0 || fseek(in, 0, SEEK_SET) != 0) {
        fclose(in);
        return geo_fail(GEO_ERR_IO, "%s: cannot read: %s", file, strerror(errno));
    }
    if ((unsigned long)n > UINT32_MAX) {
        fclose(in);
        return geo_fail(GEO_ERR_LIMIT, "%s: %ld bytes do not fit a GLB", file, n);
    }
    unsigned char *bytes = geo_alloc(a, (size_t)n ? (size_t)n : 1);
    if (!bytes) {
        fclose(in);
        return geo_fail_oom();
    }
    size_t got = fread(bytes, 1, (size_t)n, in);
    fclose(in);
    if (got != (size_t)n) {
        geo_free(a, bytes, (size_t)n ? (size_t)n : 1);
        return geo_fail(GEO_ERR_IO, "%s: read failed", file);
    }
    *data = bytes;
    *size = (size_t)n;
    return GEO_OK;
}

/* What the one-node scene holds beyond the mesh's own arrays. */
typedef struct mesh_scene {
    geo_scene scene;
    geo_scene_mesh mesh;
    geo_scene_node node;
    geo_scene_root root;
    uint32_t root_nodes[1];
    geo_mesh *views;          /* one per primitive */
    uint32_t **view_indices;  /* each view's own face_offsets and indices */
    uint32_t **view_offsets;
    uint32_t view_count;
    uint32_t zero_offset[1];
    const char **image_files; /* each image's map, to find shared ones */
} mesh_scene;

static void mesh_scene_free(mesh_scene *ms, const geo_mesh *mesh)
{
    const geo_allocator *a = mesh->allocator;
    for (uint32_t i = 0; i < ms->view_count; i++) {
        geo_mesh *v = &ms->views[i];
        if (ms->view_indices[i])
            geo_free_array(a, ms->view_indices[i], v->face_offsets[v->face_count], sizeof(uint32_t));
        if (ms->view_offsets[i])
            geo_free_array(a, ms->view_offsets[i], (uint64_t)v->face_count + 1, sizeof(uint32_t));
    }
    geo_free_array(a, ms->views, (uint64_t)mesh->material_count + 2, sizeof *ms->views);
    geo_free_array(a, ms->view_indices, (uint64_t)mesh->material_count + 2, sizeof *ms->view_indices);
    geo_free_array(a, ms->view_offsets, (uint64_t)mesh->material_count + 2, sizeof *ms->view_offsets);
    geo_free_array(a, ms->mesh.primitives, (uint64_t)mesh->material_count + 2, sizeof *ms->mesh.primitives);
    geo_free_array(a, ms->scene.materials, mesh->material_count, sizeof *ms->scene.materials);
    for (uint32_t i = 0; i < ms->scene.image_count; i++) {
        geo_scene_image *im = &ms->scene.images[i];
        geo_free(a, im->data, im->size ? im->size : 1);
    }
    uint64_t maps = (uint64_t)mesh->material_count * 2 + 1;
    geo_free_array(a, ms->scene.images, maps, sizeof *ms->scene.images);
    geo_free_array(a, ms->scene.textures, maps, sizeof *ms->scene.textures);
    geo_free_array(a, ms->image_files, maps, sizeof *ms->image_files);
}

static uint32_t face_slot(const geo_mesh *m, uint32_t f)
{
    uint32_t mat = m->face_materials ? m->face_materials[f] : GEO_NO_MATERIAL;
    return mat < m->material_count ? mat : m->material_count;
}

/* One primitive per material slot used, in first-use order, each a view of
 * the mesh with only that slot's faces; then one for the lines and points. */
static geo_status add_primitives(mesh_scene *ms, const geo_mesh *m)
{
    const geo_allocator *a = m->allocator;
    uint64_t slots = (uint64_t)m->material_count + 2;
    ms->views = geo_alloc_zeroed(a, geo_array_bytes(slots, sizeof *ms->views));
    ms->view_indices = geo_alloc_zeroed(a, geo_array_bytes(slots, sizeof *ms->view_indices));
    ms->view_offsets = geo_alloc_zeroed(a, geo_array_bytes(slots, sizeof *ms->view_offsets));
    ms->mesh.primitives = geo_alloc_zeroed(a, geo_array_bytes(slots, sizeof *ms->mesh.primitives));
    bool *done = geo_alloc_zeroed(a, (size_t)m->material_count + 1);
    geo_status s = ms->views && ms->view_indices && ms->view_offsets && ms->mesh.primitives && done ? GEO_OK
                                                                                                   : geo_fail_oom();
    for (uint32_t f0 = 0; f0 < m->face_count && !s; f0++) {
        uint32_t slot = face_slot(m, f0);
        if (done[slot])
            continue;
        done[slot] = true;
        uint32_t faces = 0, corners = 0;
        for (uint32_t f = f0; f < m->face_count; f++)
            if (face_slot(m, f) == slot) {
                faces++;
                corners += geo_mesh_face_size(m, f);
            }
        uint32_t *offsets = geo_alloc_array(a, (uint64_t)faces + 1, sizeof *offsets);
        uint32_t *indices = geo_alloc_array(a, corners, sizeof *indices);
        if (!offsets || !indices) {
            geo_free_array(a, offsets, (uint64_t)faces + 1, sizeof *offsets);
            geo_free_array(a, indices, corners, sizeof *indices);
            s = geo_fail_oom();
            break;
        }
        uint32_t v = ms->view_count++;
        ms->view_offsets[v] = offsets;
        ms->view_indices[v] = indices;
        geo_mesh *view = &ms->views[v];
        *view = *m;
        view->face_count = 0;
        view->face_offsets = offsets;
        offsets[0] = 0;
        for (uint32_t f = f0; f < m->face_count; f++) {
            if (face_slot(m, f) != slot)
                continue;
            uint32_t n = geo_mesh_face_size(m, f), at = offsets[view->face_count];
            memcpy(indices + at, geo_mesh_face(m, f), n * sizeof *indices);
            offsets[++view->face_count] = at + n;
        }
        view->indices = indices;
        view->face_materials = NULL;
        view->face_smoothing = NULL;
        view->line_count = view->point_count = 0;
        ms->mesh.primitives[v].material = slot < m->material_count ? (int32_t)slot : GEO_SCENE_NONE;
    }
    if (!s && (m->line_count || m->point_count)) {
        uint32_t v = ms->view_count++;
        geo_mesh *view = &ms->views[v];
        *view = *m;
        view->face_count = 0;
        view->face_offsets = ms->zero_offset;
        view->face_materials = NULL;
        ms->mesh.primitives[v].material = GEO_SCENE_NONE;
    }
    for (uint32_t v = 0; v < ms->view_count && !s; v++) {
        geo_scene_primitive *p = &ms->mesh.primitives[v];
        p->mesh = &ms->views[v];
        p->mode = ms->views[v].face_count ? GEO_PRIMITIVE_TRIANGLES : GEO_PRIMITIVE_LINES;
        p->vertex_source = v ? 0 : GEO_SCENE_NONE;
    }
    ms->mesh.primitive_count = ms->view_count;
    geo_free(a, done, (size_t)m->material_count + 1);
    return s;
}

/* The image of map `file` (an existing one when another map named it). */
static geo_status image_for(mesh_scene *ms, const geo_mesh *m, const char *file, bool embed, int32_t *texture)
{
    geo_scene *sc = &ms->scene;
    for (uint32_t i = 0; i < sc->image_count; i++)
        if (strcmp(ms->image_files[i], file) == 0) {
            *texture = (int32_t)i;
            return GEO_OK;
        }
    uint32_t i = sc->image_count;
    geo_scene_image *im = &sc->images[i];
    memset(im, 0, sizeof *im);
    im->buffer_view = GEO_SCENE_NONE;
    if (embed) {
        geo_status s = geo_gltf_read_image_file(m->allocator, file, &im->data, &im->size);
        if (s)
            return s;
        /* the file's base name as the image's name: reading the .glb back
         * into OBJ/MTL names the texture by it again */
        const char *base = strrchr(file, '/');
        im->name = (char *)(base ? base + 1 : file);
    } else {
        im->uri = (char *)file;
    }
    ms->image_files[i] = file;
    sc->textures[i].name = NULL;
    sc->textures[i].image = (int32_t)i;
    sc->textures[i].sampler = GEO_SCENE_NONE;
    sc->image_count = sc->texture_count = i + 1;
    *texture = (int32_t)i;
    return GEO_OK;
}

static geo_status add_materials(mesh_scene *ms, const geo_mesh *m, bool embed)
{
    geo_scene *sc = &ms->scene;
    const geo_allocator *a = m->allocator;
    uint64_t maps = (uint64_t)m->material_count * 2 + 1;
    sc->materials = geo_alloc_array(a, m->material_count, sizeof *sc->materials);
    sc->images = geo_alloc_array(a, maps, sizeof *sc->images);
    sc->textures = geo_alloc_array(a, maps, sizeof *sc->textures);
    ms->image_files = geo_alloc_array(a, maps, sizeof *ms->image_files);
    if (!sc->materials || !sc->images || !sc->textures || !ms->image_files)
        return geo_fail_oom();
    geo_status s = GEO_OK;
    for (uint32_t i = 0; i < m->material_count && !s; i++) {
        const geo_material *mt = &m->materials[i];
        geo_scene_material *o = &sc->materials[i];
        geo_scene_material_init(o);
        sc->material_count = i + 1;
        o->name = mt->name;
        for (int k = 0; k < 3; k++) {
            o->base_color[k] = mt->diffuse[k];
            o->emissive[k] = mt->emissive[k];
        }
        o->base_color[3] = mt->opacity;
        o->metallic = 0.0f; /* OBJ's materials are dielectrics */
        o->roughness = 1.0f;
        o->alpha_mode = mt->opacity < 1.0f ? GEO_ALPHA_BLEND : GEO_ALPHA_OPAQUE;
        if (mt->map_diffuse)
            s = image_for(ms, m, mt->map_diffuse, embed, &o->base_color_texture.texture);
        if (!s && mt->map_bump)
            s = image_for(ms, m, mt->map_bump, embed, &o->normal_texture.texture);
    }
    return s;
}

geo_status geo_gltf_write_mesh_stream(FILE *out, const char *path, const geo_mesh *mesh,
                                      const geo_write_options *options, const geo_gltf_write_options *gltf, bool glb)
{
    mesh_scene ms;
    memset(&ms, 0, sizeof ms);
    geo_scene *sc = &ms.scene;
    sc->allocator = mesh->allocator;
    sc->default_scene = 0;
    sc->scene_count = 1;
    sc->scenes = &ms.root;
    geo_status s = mesh->vertex_count ? add_primitives(&ms, mesh) : GEO_OK;
    bool any = false;
    for (uint32_t p = 0; p < ms.mesh.primitive_count; p++) {
        const geo_mesh *v = ms.mesh.primitives[p].mesh;
        any = any || v->face_count || v->line_count || v->point_count;
    }
    if (!s && any) {
        sc->mesh_count = 1;
        sc->meshes = &ms.mesh;
        geo_scene_node_init(&ms.node);
        ms.node.mesh = 0;
        sc->node_count = 1;
        sc->nodes = &ms.node;
        ms.root.node_count = 1;
        ms.root.nodes = ms.root_nodes;
    }
    if (!s && mesh->material_count && !options->no_materials)
        s = add_materials(&ms, mesh, glb && path && options->source_path);
    if (!s)
        s = geo_gltf_write_scene_stream(out, path, sc, NULL, options, gltf, glb);
    mesh_scene_free(&ms, mesh);
    return s;
}

geo_status geo_mesh_write_gltf(const char *path, const geo_mesh *mesh, const geo_write_options *options,
                               const geo_gltf_write_options *gltf)
{
    geo_write_options defaults = geo_write_options_default();
    if (!options)
        options = &defaults;
    geo_format format = options->format ? options->format : geo_format_from_path(path);
    if (format != GEO_FORMAT_GLTF && format != GEO_FORMAT_GLB)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: compressed output is glTF (.gltf or .glb)", path);
    return geo_mesh_write_format(path, mesh, options, format, gltf);
}
