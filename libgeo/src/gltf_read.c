/* The glTF 2.0 reader: .gltf (JSON, with .bin files and data URIs beside
 * it) and .glb into a geo_scene, and through geo_mesh_read as the scene
 * flattened. The steps, each in its own file: container and buffers
 * (gltf_buffers.c), images, samplers, textures and materials
 * (gltf_material.c), meshes (gltf_mesh.c, accessors in gltf_accessor.c);
 * nodes and scenes here. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "geo/scene.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/format_io.h"
#include "internal/gltf.h"
#include "internal/gltf_io.h"

/* Extensions whose meaning this reader honours (or that change nothing it
 * reads); any other in extensionsRequired is refused. */
static const char *const supported_extensions[] = {
    "KHR_mesh_quantization", "KHR_materials_unlit", "KHR_texture_transform",
};

static bool is_supported(const char *name)
{
    for (size_t i = 0; i < GEO_COUNT_OF(supported_extensions); i++)
        if (strcmp(name, supported_extensions[i]) == 0)
            return true;
#ifdef GEO_HAVE_DRACO
    if (strcmp(name, "KHR_draco_mesh_compression") == 0)
        return true;
#endif
    if (strcmp(name, "EXT_meshopt_compression") == 0)
        return geo_gltf_meshopt_supported();
    return false;
}

static geo_status read_string_list(geo_gltf_ctx *c, const char *key, char ***out, uint32_t *count)
{
    json_t *arr;
    geo_status s = geo_gltf_get_array(c, c->root, key, "", &arr);
    if (s || !arr)
        return s;
    size_t n = json_array_size(arr);
    if (n == 0)
        return GEO_OK;
    if (n > 4096)
        return geo_gltf_fail(c, GEO_ERR_LIMIT, key, "%zu entries", n);
    *out = geo_alloc_zeroed(c->allocator, geo_array_bytes(n, sizeof(char *)));
    if (!*out)
        return geo_fail_oom();
    *count = (uint32_t)n;
    for (size_t i = 0; i < n && !s; i++) {
        json_t *e = json_array_get(arr, i);
        if (!json_is_string(e))
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, key, "entry %zu is not a string", i);
        s = geo_gltf_strdup(c, json_string_value(e), &(*out)[i]);
    }
    return s;
}

/* The top level's members of a known type are checked before any buffer
 * is loaded, so a schema error is reported as such, not as a later symptom. */
static geo_status check_top_level(const geo_gltf_ctx *c)
{
    static const char *const arrays[] = {"accessors", "animations", "buffers", "bufferViews", "cameras",
                                         "extensionsRequired", "extensionsUsed", "images", "materials", "meshes",
                                         "nodes", "samplers", "scenes", "skins", "textures"};
    json_t *v;
    geo_status s = GEO_OK;
    for (size_t i = 0; i < GEO_COUNT_OF(arrays) && !s; i++)
        s = geo_gltf_get_array(c, c->root, arrays[i], "", &v);
    if (!s && (v = json_object_get(c->root, "scene")) && !json_is_integer(v))
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, "scene", "expected an index");
    return s;
}

static geo_status read_asset(geo_gltf_ctx *c, geo_scene *scene)
{
    geo_status top = check_top_level(c);
    if (top)
        return top;
    json_t *asset;
    const char *version, *generator;
    geo_status s = geo_gltf_get_object(c, c->root, "asset", "", &asset);
    if (!s && !asset)
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, "asset", "missing");
    if (!s)
        s = geo_gltf_get_string(c, asset, "version", "asset", &version);
    if (!s && !version)
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, "asset.version", "missing");
    if (!s && strncmp(version, "2.", 2) != 0)
        s = geo_gltf_fail(c, GEO_ERR_UNSUPPORTED, "asset.version", "glTF %.16s (only 2.x is read)", version);
    if (!s)
        s = geo_gltf_get_string(c, asset, "generator", "asset", &generator);
    if (!s)
        s = geo_gltf_strdup(c, generator, &scene->generator);
    if (!s)
        s = read_string_list(c, "extensionsUsed", &scene->extensions_used, &scene->extensions_used_count);
    if (!s)
        s = read_string_list(c, "extensionsRequired", &scene->extensions_required, &scene->extensions_required_count);
    for (uint32_t i = 0; i < scene->extensions_required_count && !s; i++)
        if (!is_supported(scene->extensions_required[i]))
            s = geo_gltf_fail(c, GEO_ERR_UNSUPPORTED, "extensionsRequired",
                              "extension %.64s is not supported", scene->extensions_required[i]);
    return s;
}

static geo_status read_index_list(geo_gltf_ctx *c, json_t *obj, const char *key, const char *path, uint32_t limit,
                                  const char *what, uint32_t **out, uint32_t *count)
{
    json_t *arr;
    geo_status s = geo_gltf_get_array(c, obj, key, path, &arr);
    if (s || !arr || json_array_size(arr) == 0)
        return s;
    size_t n = json_array_size(arr);
    char where[160];
    snprintf(where, sizeof where, "%s.%s", path, key);
    if (n > limit)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "%zu entries for %u %s", n, limit, what);
    *out = geo_alloc_array(c->allocator, n, sizeof **out);
    if (!*out)
        return geo_fail_oom();
    *count = (uint32_t)n;
    for (size_t i = 0; i < n; i++) {
        json_t *e = json_array_get(arr, i);
        if (!json_is_integer(e) || json_integer_value(e) < 0 || json_integer_value(e) >= (json_int_t)limit)
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "entry %zu is not an index below %u (%u %s)", i,
                                 limit, limit, what);
        (*out)[i] = (uint32_t)json_integer_value(e);
    }
    return GEO_OK;
}

static geo_status read_node(geo_gltf_ctx *c, json_t *obj, uint32_t index, geo_scene *scene, geo_scene_node *n)
{
    char path[64];
    snprintf(path, sizeof path, "nodes[%u]", index);
    const char *name;
    geo_status s = geo_gltf_get_string(c, obj, "name", path, &name);
    if (!s)
        s = geo_gltf_strdup(c, name, &n->name);
    if (!s)
        s = geo_gltf_get_index(c, obj, "mesh", path, scene->mesh_count, "mesh", &n->mesh);
    if (!s)
        s = read_index_list(c, obj, "children", path, scene->node_count, "nodes", &n->children, &n->child_count);
    if (!s && json_object_get(obj, "matrix")) {
        n->has_matrix = true;
        s = geo_gltf_get_floats(c, obj, "matrix", path, n->matrix, 16);
    }
    if (!s)
        s = geo_gltf_get_floats(c, obj, "translation", path, n->translation, 3);
    if (!s)
        s = geo_gltf_get_floats(c, obj, "rotation", path, n->rotation, 4);
    if (!s)
        s = geo_gltf_get_floats(c, obj, "scale", path, n->scale, 3);
    if (!s && (json_object_get(obj, "skin") || json_object_get(obj, "weights")))
        geo_read_warn(c->stats, "%s: %s: skin and morph weights are not read", c->name, path);
    return s;
}

/* glTF node graphs are disjoint strict trees: no node has two parents and
 * no node is its own ancestor (§3.5.3). A walk up the parent links from
 * every node, marking the ones finished, finds a cycle in linear time. */
static geo_status check_forest(const geo_gltf_ctx *c, const geo_scene *scene)
{
    uint32_t n = scene->node_count;
    if (!n)
        return GEO_OK;
    const geo_allocator *a = c->allocator;
    uint32_t *parent = geo_alloc_array(a, n, sizeof *parent);
    unsigned char *state = geo_alloc_zeroed(a, n);
    geo_status s = parent && state ? GEO_OK : geo_fail_oom();
    for (uint32_t i = 0; i < n && !s; i++)
        parent[i] = UINT32_MAX;
    for (uint32_t i = 0; i < n && !s; i++)
        for (uint32_t k = 0; k < scene->nodes[i].child_count && !s; k++) {
            uint32_t child = scene->nodes[i].children[k];
            char path[80];
            snprintf(path, sizeof path, "nodes[%u].children[%u]", i, k);
            if (child == i)
                s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "node %u is its own child", i);
            else if (parent[child] != UINT32_MAX)
                s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "node %u already has parent %u", child,
                                  parent[child]);
            else
                parent[child] = i;
        }
    /* state: 0 unvisited, 1 on the current walk, 2 known to reach a root */
    for (uint32_t i = 0; i < n && !s; i++) {
        uint32_t v = i;
        while (v != UINT32_MAX && state[v] == 0) {
            state[v] = 1;
            v = parent[v];
        }
        if (v != UINT32_MAX && state[v] == 1) {
            char path[32];
            snprintf(path, sizeof path, "nodes[%u]", v);
            s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "the node hierarchy has a cycle through node %u", v);
        }
        for (uint32_t w = i; w != UINT32_MAX && state[w] == 1; w = parent[w])
            state[w] = 2;
    }
    geo_free_array(a, parent, n, sizeof *parent);
    geo_free(a, state, n);
    return s;
}

static geo_status read_nodes(geo_gltf_ctx *c, geo_scene *scene)
{
    json_t *arr;
    uint32_t n;
    geo_status s = geo_gltf_top_array(c, "nodes", &arr, &n);
    if (s || !n)
        return s;
    if ((s = geo_gltf_alloc_array(c, n, sizeof *scene->nodes, "nodes", (void **)&scene->nodes)))
        return s;
    scene->node_count = n;
    for (uint32_t i = 0; i < n; i++)
        geo_scene_node_init(&scene->nodes[i]);
    for (uint32_t i = 0; i < n && !s; i++)
        s = read_node(c, json_array_get(arr, i), i, scene, &scene->nodes[i]);
    return s ? s : check_forest(c, scene);
}

static geo_status read_scenes(geo_gltf_ctx *c, geo_scene *scene)
{
    json_t *arr;
    uint32_t n;
    geo_status s = geo_gltf_top_array(c, "scenes", &arr, &n);
    if (s)
        return s;
    if ((s = geo_gltf_alloc_array(c, n, sizeof *scene->scenes, "scenes", (void **)&scene->scenes)))
        return s;
    scene->scene_count = n;
    for (uint32_t i = 0; i < n && !s; i++) {
        json_t *obj = json_array_get(arr, i);
        geo_scene_root *r = &scene->scenes[i];
        char path[64];
        snprintf(path, sizeof path, "scenes[%u]", i);
        const char *name;
        s = geo_gltf_get_string(c, obj, "name", path, &name);
        if (!s)
            s = geo_gltf_strdup(c, name, &r->name);
        if (!s)
            s = read_index_list(c, obj, "nodes", path, scene->node_count, "nodes", &r->nodes, &r->node_count);
    }
    if (!s)
        s = geo_gltf_get_index(c, c->root, "scene", "", scene->scene_count, "scene", &scene->default_scene);
    return s;
}

static void note_dropped(geo_gltf_ctx *c, const char *key)
{
    json_t *v = json_object_get(c->root, key);
    if (json_is_array(v) && json_array_size(v))
        geo_read_warn(c->stats, "%s: %zu %s are not read", c->name, json_array_size(v), key);
}

/* The directory of `name` ("" when it has none), for external URIs. */
static void directory_of(const char *name, char *dir, size_t size)
{
    const char *slash = name ? strrchr(name, '/') : NULL;
    size_t n = slash ? (size_t)(slash - name) : 0;
    if (slash == name)
        n = 1; /* "/x.gltf": the root */
    if (n >= size)
        n = 0;
    memcpy(dir, name, n);
    dir[n] = '\0';
}

static bool looks_like_glb(const unsigned char *data, size_t size)
{
    return size >= 4 && memcmp(data, "glTF", 4) == 0;
}

geo_status geo_scene_read_memory(const void *data, size_t size, const char *name, const geo_read_options *options,
                                 geo_scene **out, geo_read_stats *stats)
{
    geo_read_stats local;
    if (!stats)
        stats = &local;
    geo_gltf_ctx c;
    memset(&c, 0, sizeof c);
    char dir[4096];
    directory_of(name, dir, sizeof dir);
    c.name = name ? name : "<memory>";
    c.base_dir = name && strcmp(name, "-") != 0 ? dir : NULL;
    c.allocator = options ? options->allocator : NULL;
    c.memory_limit = options && options->memory_limit ? options->memory_limit : GEO_DEFAULT_MEMORY_LIMIT;
    c.stats = stats;
    stats->bytes = size;
    *out = NULL;

    geo_format format = options && options->format ? options->format : name ? geo_format_from_path(name)
                                                                                : GEO_FORMAT_AUTO;
    const unsigned char *bytes = data;
    const char *json = data;
    size_t json_size = size;
    geo_status s = GEO_OK;
    /* A .glb is a container; so is a .gltf that starts with the GLB magic
     * (files renamed by hand): the magic decides. */
    if (format == GEO_FORMAT_GLB || looks_like_glb(bytes, size)) {
        c.is_glb = true;
        s = geo_gltf_parse_glb(&c, bytes, size, &json, &json_size);
    }
    if (!s)
        s = geo_gltf_parse_json(&c, json, json_size);
    geo_scene *scene = NULL;
    if (!s)
        s = geo_scene_create(c.allocator, &scene);
    if (!s)
        s = read_asset(&c, scene);
    if (!s)
        s = geo_gltf_load_buffers(&c);
    if (!s) {
        json_t *acc;
        s = geo_gltf_top_array(&c, "accessors", &acc, &c.accessor_count);
    }
    if (!s)
        s = geo_gltf_read_images(&c, scene);
    if (!s)
        s = geo_gltf_read_samplers(&c, scene);
    if (!s)
        s = geo_gltf_read_textures(&c, scene);
    if (!s)
        s = geo_gltf_read_materials(&c, scene);
    if (!s)
        s = geo_gltf_read_meshes(&c, scene);
    if (!s)
        s = read_nodes(&c, scene);
    if (!s)
        s = read_scenes(&c, scene);
    if (!s) {
        note_dropped(&c, "animations");
        note_dropped(&c, "skins");
    }
    geo_gltf_free_buffers(&c);
    if (c.root)
        json_decref(c.root);
    if (s) {
        geo_scene_destroy(scene);
        return s;
    }
    *out = scene;
    return GEO_OK;
}

static geo_status read_scene_stream(FILE *in, const char *name, const geo_read_options *options, geo_scene **out,
                                    geo_read_stats *stats)
{
    const geo_allocator *a = options ? options->allocator : NULL;
    uint64_t limit = options && options->memory_limit ? options->memory_limit : GEO_DEFAULT_MEMORY_LIMIT;
    unsigned char *data = NULL;
    size_t size = 0, capacity = 0;
    geo_status s = geo_read_whole_stream(in, name, a, limit, &data, &size, &capacity);
    if (s)
        return s;
    s = geo_scene_read_memory(data, size, name, options, out, stats);
    geo_free(a, data, capacity);
    return s;
}

geo_status geo_scene_read(const char *path, const geo_read_options *options, geo_scene **out,
                          geo_read_stats *stats)
{
    geo_read_stats local;
    if (!stats)
        stats = &local;
    memset(stats, 0, sizeof *stats);
    geo_format format = options && options->format ? options->format : geo_format_from_path(path);
    if (format != GEO_FORMAT_GLTF && format != GEO_FORMAT_GLB)
        return geo_fail(GEO_ERR_UNSUPPORTED, "%s: scenes are read from .gltf and .glb files", path);
    stats->format = format;
    if (strcmp(path, "-") == 0)
        return read_scene_stream(stdin, path, options, out, stats);
    FILE *in = fopen(path, "rb");
    if (!in)
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    geo_status s = read_scene_stream(in, path, options, out, stats);
    fclose(in);
    return s;
}

geo_status geo_gltf_read_stream(FILE *in, const char *name, const geo_read_options *options, geo_mesh *mesh,
                                geo_read_stats *stats)
{
    geo_scene *scene;
    geo_read_options o = *options;
    o.allocator = mesh->allocator;
    geo_status s = read_scene_stream(in, name, &o, &scene, stats);
    if (s)
        return s;
    geo_mesh *flat;
    s = geo_scene_flatten(scene, GEO_SCENE_NONE, &flat);
    geo_scene_destroy(scene);
    if (s) {
        char message[512];
        snprintf(message, sizeof message, "%s", geo_last_error());
        return geo_fail(s, "%s: %s", name, message);
    }
    /* The caller's mesh takes the flattened one's contents. */
    geo_mesh tmp = *mesh;
    *mesh = *flat;
    *flat = tmp;
    geo_mesh_destroy(flat);
    return GEO_OK;
}
