/* What a glTF holds that geo_scene does not model, kept verbatim so that a
 * scene whose geometry is unchanged (geo convert) is written with it again:
 * animations and skins (their JSON as it is), each node's skin and morph
 * weights, each mesh's weights, each primitive's JOINTS_n / WEIGHTS_n
 * attributes and morph targets (with its TANGENT, which targets may
 * displace), and the bytes of every accessor these use
 * (glTF 2.0 §3.7.2.2, §3.7.3, §3.11). Accessor indices are renumbered into
 * the extras' own list; node, skin and mesh indices stay the file's, which
 * the scene writer keeps. What cannot be carried as bytes (a sparse
 * accessor, a Draco-compressed primitive's skin data) is refused with a
 * message naming it, and the caller drops the extras with a warning. */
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

typedef struct reader {
    geo_gltf_ctx *c;
    geo_scene_extras *x;
    int32_t *local; /* file accessor → extras accessor, -1 unset */
} reader;

static uint32_t type_components(const char *t)
{
    static const struct {
        const char *name;
        uint32_t n;
    } types[] = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT2", 4}, {"MAT3", 9}, {"MAT4", 16}};
    for (size_t i = 0; t && i < GEO_COUNT_OF(types); i++)
        if (strcmp(t, types[i].name) == 0)
            return types[i].n;
    return 0;
}

/* accessors[index] copied into the extras (once), as a tightly packed
 * view (a vertex attribute's elements padded to 4 bytes, §3.6.2.4). */
static geo_status take_accessor(reader *r, json_t *ref, const char *path, bool vertex, json_t **renumbered)
{
    geo_gltf_ctx *c = r->c;
    if (!json_is_integer(ref) || json_integer_value(ref) < 0 || json_integer_value(ref) >= (json_int_t)c->accessor_count)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "not an accessor index below %u", c->accessor_count);
    uint32_t index = (uint32_t)json_integer_value(ref);
    if (r->local[index] < 0) {
        char apath[48];
        snprintf(apath, sizeof apath, "accessors[%u]", index);
        json_t *obj = json_array_get(json_object_get(c->root, "accessors"), index);
        uint64_t type = 0, count = 0, offset = 0;
        const char *kind;
        int32_t view;
        geo_status s = geo_gltf_get_uint(c, obj, "componentType", apath, true, UINT32_MAX, &type);
        if (!s)
            s = geo_gltf_get_uint(c, obj, "count", apath, true, UINT32_MAX, &count);
        if (!s)
            s = geo_gltf_get_string(c, obj, "type", apath, &kind);
        if (!s)
            s = geo_gltf_get_uint(c, obj, "byteOffset", apath, false, UINT64_MAX >> 1, &offset);
        if (!s)
            s = geo_gltf_get_index(c, obj, "bufferView", apath, c->view_count, "buffer view", &view);
        if (s)
            return s;
        uint32_t components = type_components(kind), size = geo_gltf_component_size((uint32_t)type);
        if (!components || !size || !count)
            return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, apath, "not an accessor of a known type with elements");
        if (json_object_get(obj, "sparse"))
            return geo_gltf_fail(c, GEO_ERR_UNSUPPORTED, apath, "sparse: not kept as bytes");
        if (components > 4 && size < 4) /* MAT2 / MAT3 of bytes or shorts pad their columns */
            return geo_gltf_fail(c, GEO_ERR_UNSUPPORTED, apath, "%s of %u-byte components: not kept", kind, size);
        uint64_t elem = (uint64_t)components * size, out_stride = vertex ? (elem + 3) / 4 * 4 : elem;
        uint64_t bytes = count * out_stride;
        if (bytes > c->memory_limit || bytes > SIZE_MAX)
            return geo_gltf_fail(c, GEO_ERR_LIMIT, apath, "%llu bytes", (unsigned long long)bytes);
        const unsigned char *src = NULL;
        uint64_t stride = elem;
        if (view >= 0) {
            const geo_gltf_view *v = &c->views[view];
            stride = v->stride ? v->stride : elem;
            if (offset > v->bytes.size || (count - 1) > (v->bytes.size - offset) / stride ||
                (count - 1) * stride + elem > v->bytes.size - offset)
                return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, apath, "elements beyond buffer view %d", view);
            src = v->bytes.data + offset;
        }
        geo_scene_extras *x = r->x;
        if (x->accessor_count == x->accessor_capacity) {
            uint32_t cap = x->accessor_capacity ? x->accessor_capacity * 2 : 16;
            geo_extras_accessor *p =
                geo_realloc(x->allocator, x->accessors, x->accessor_capacity * sizeof *p, cap * sizeof *p);
            if (!p)
                return geo_fail_oom();
            x->accessors = p;
            x->accessor_capacity = cap;
        }
        geo_extras_accessor *a = &x->accessors[x->accessor_count];
        memset(a, 0, sizeof *a);
        a->data = geo_alloc_zeroed(x->allocator, (size_t)bytes);
        a->json = json_pack("{s:I,s:I,s:s}", "componentType", (json_int_t)type, "count", (json_int_t)count, "type",
                            kind);
        if (!a->data || !a->json) {
            geo_free(x->allocator, a->data, (size_t)bytes);
            json_decref(a->json);
            return geo_fail_oom();
        }
        a->size = (size_t)bytes;
        a->stride = out_stride != elem ? (uint32_t)out_stride : 0;
        a->vertex = vertex;
        x->accessor_count++;
        for (uint64_t i = 0; src && i < count; i++)
            memcpy(a->data + i * out_stride, src + i * stride, (size_t)elem);
        const char *keep[] = {"normalized", "min", "max", "name"};
        for (size_t k = 0; k < GEO_COUNT_OF(keep); k++) {
            json_t *v = json_object_get(obj, keep[k]);
            if (v && json_object_set_new(a->json, keep[k], json_deep_copy(v)))
                return geo_fail_oom();
        }
        r->local[index] = (int32_t)(x->accessor_count - 1);
    }
    *renumbered = json_integer(r->local[index]);
    return *renumbered ? GEO_OK : geo_fail_oom();
}

/* obj[key], an accessor index, renumbered in place (absent: nothing). */
static geo_status renumber(reader *r, json_t *obj, const char *key, const char *path, bool vertex)
{
    json_t *ref = json_is_object(obj) ? json_object_get(obj, key) : NULL;
    if (!ref)
        return GEO_OK;
    char where[160];
    snprintf(where, sizeof where, "%s.%s", path, key);
    json_t *n;
    geo_status s = take_accessor(r, ref, where, vertex, &n);
    if (!s && json_object_set_new(obj, key, n))
        s = geo_fail_oom();
    return s;
}

static geo_status check_node_index(const geo_gltf_ctx *c, json_t *v, uint32_t nodes, const char *path)
{
    if (!json_is_integer(v) || json_integer_value(v) < 0 || json_integer_value(v) >= (json_int_t)nodes)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "not a node index below %u", nodes);
    return GEO_OK;
}

static void describe_add(geo_scene_extras *x, const char *text)
{
    size_t n = strlen(x->description);
    snprintf(x->description + n, sizeof x->description - n, "%s%s", n ? ", " : "", text);
}

/* "2 animations (Walk, #1)" for the description. */
static void describe_list(geo_scene_extras *x, json_t *arr, const char *one, const char *many)
{
    size_t n = json_array_size(arr);
    if (!n)
        return;
    char text[400];
    size_t o = (size_t)snprintf(text, sizeof text, "%zu %s (", n, n == 1 ? one : many);
    for (size_t i = 0; i < n && o + 40 < sizeof text; i++) {
        const char *name = json_string_value(json_object_get(json_array_get(arr, i), "name"));
        if (name)
            o += (size_t)snprintf(text + o, sizeof text - o, "%s%.32s", i ? ", " : "", name);
        else
            o += (size_t)snprintf(text + o, sizeof text - o, "%s#%zu", i ? ", " : "", i);
    }
    snprintf(text + o, sizeof text - o, ")");
    describe_add(x, text);
}

static geo_status read_animations_and_skins(reader *r)
{
    geo_gltf_ctx *c = r->c;
    geo_scene_extras *x = r->x;
    json_t *anims = json_object_get(c->root, "animations"), *skins = json_object_get(c->root, "skins");
    geo_status s = GEO_OK;
    if (json_array_size(anims)) {
        x->animations = json_deep_copy(anims);
        if (!x->animations)
            return geo_fail_oom();
        for (size_t i = 0; i < json_array_size(x->animations) && !s; i++) {
            json_t *a = json_array_get(x->animations, i);
            json_t *samplers = json_object_get(a, "samplers"), *channels = json_object_get(a, "channels");
            char path[96];
            for (size_t k = 0; k < json_array_size(samplers) && !s; k++) {
                snprintf(path, sizeof path, "animations[%zu].samplers[%zu]", i, k);
                s = renumber(r, json_array_get(samplers, k), "input", path, false);
                if (!s)
                    s = renumber(r, json_array_get(samplers, k), "output", path, false);
            }
            for (size_t k = 0; k < json_array_size(channels) && !s; k++) {
                json_t *node = json_object_get(json_object_get(json_array_get(channels, k), "target"), "node");
                snprintf(path, sizeof path, "animations[%zu].channels[%zu].target.node", i, k);
                if (node)
                    s = check_node_index(c, node, x->node_count, path);
            }
        }
        describe_list(x, x->animations, "animation", "animations");
    }
    if (!s && json_array_size(skins)) {
        x->skins = json_deep_copy(skins);
        if (!x->skins)
            return geo_fail_oom();
        for (size_t i = 0; i < json_array_size(x->skins) && !s; i++) {
            json_t *skin = json_array_get(x->skins, i), *joints = json_object_get(skin, "joints");
            char path[64];
            snprintf(path, sizeof path, "skins[%zu]", i);
            s = renumber(r, skin, "inverseBindMatrices", path, false);
            for (size_t k = 0; k < json_array_size(joints) && !s; k++) {
                snprintf(path, sizeof path, "skins[%zu].joints[%zu]", i, k);
                s = check_node_index(c, json_array_get(joints, k), x->node_count, path);
            }
            if (!s && json_object_get(skin, "skeleton")) {
                snprintf(path, sizeof path, "skins[%zu].skeleton", i);
                s = check_node_index(c, json_object_get(skin, "skeleton"), x->node_count, path);
            }
        }
        describe_list(x, x->skins, "skin", "skins");
    }
    return s;
}

static geo_status read_nodes(reader *r)
{
    geo_gltf_ctx *c = r->c;
    geo_scene_extras *x = r->x;
    json_t *nodes = json_object_get(c->root, "nodes");
    size_t skins = json_array_size(x->skins);
    x->nodes = json_array();
    if (!x->nodes)
        return geo_fail_oom();
    for (size_t i = 0; i < json_array_size(nodes); i++) {
        json_t *n = json_array_get(nodes, i), *skin = json_object_get(n, "skin"), *weights = json_object_get(n, "weights");
        json_t *o = json_object();
        if (!o || json_array_append_new(x->nodes, o))
            return geo_fail_oom();
        if (skin) {
            char path[48];
            snprintf(path, sizeof path, "nodes[%zu].skin", i);
            if (!json_is_integer(skin) || json_integer_value(skin) < 0 || (size_t)json_integer_value(skin) >= skins)
                return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, path, "not a skin index below %zu", skins);
            json_object_set_new(o, "skin", json_deep_copy(skin));
            x->any = true;
        }
        if (json_is_array(weights)) {
            json_object_set_new(o, "weights", json_deep_copy(weights));
            x->any = true;
        }
    }
    return GEO_OK;
}

static bool is_skin_attribute(const char *key)
{
    return strncmp(key, "JOINTS_", 7) == 0 || strncmp(key, "WEIGHTS_", 8) == 0;
}

static geo_status read_meshes(reader *r)
{
    geo_gltf_ctx *c = r->c;
    geo_scene_extras *x = r->x;
    json_t *meshes = json_object_get(c->root, "meshes");
    x->meshes = json_array();
    if (!x->meshes)
        return geo_fail_oom();
    uint32_t morphed = 0;
    char names[200] = "";
    geo_status s = GEO_OK;
    for (size_t i = 0; i < json_array_size(meshes) && !s; i++) {
        json_t *m = json_array_get(meshes, i), *prims = json_object_get(m, "primitives");
        json_t *o = json_pack("{s:[]}", "primitives");
        if (!o || json_array_append_new(x->meshes, o))
            return geo_fail_oom();
        json_t *out_prims = json_object_get(o, "primitives");
        if (json_is_array(json_object_get(m, "weights")))
            json_object_set_new(o, "weights", json_deep_copy(json_object_get(m, "weights")));
        bool has_targets = false;
        for (size_t p = 0; p < json_array_size(prims) && !s; p++) {
            json_t *pr = json_array_get(prims, p), *attrs = json_object_get(pr, "attributes");
            json_t *targets = json_object_get(pr, "targets");
            json_t *q = json_pack("{s:{},s:I}", "attributes", "vertices", (json_int_t)-1);
            if (!q || json_array_append_new(out_prims, q))
                return geo_fail_oom();
            json_t *qa = json_object_get(q, "attributes");
            char path[96];
            snprintf(path, sizeof path, "meshes[%zu].primitives[%zu]", i, p);
            const char *key;
            json_t *value;
            bool extra = json_array_size(targets) > 0;
            json_object_foreach(attrs, key, value) extra = extra || is_skin_attribute(key);
            if (!extra)
                continue;
            json_t *ext = json_object_get(pr, "extensions");
            if (json_object_get(ext, "KHR_draco_mesh_compression"))
                return geo_gltf_fail(c, GEO_ERR_UNSUPPORTED, path,
                                     "Draco-compressed: its skin weights and morph targets are not kept");
            json_t *position = json_array_get(json_object_get(c->root, "accessors"),
                                              (size_t)json_integer_value(json_object_get(attrs, "POSITION")));
            json_object_set_new(q, "vertices", json_deep_copy(json_object_get(position, "count")));
            char apath[128];
            snprintf(apath, sizeof apath, "%s.attributes", path);
            json_object_foreach(attrs, key, value)
            {
                /* a morph target's TANGENT needs the base primitive's, which geo_scene does not hold */
                if (!(is_skin_attribute(key) || strcmp(key, "TANGENT") == 0) || s)
                    continue;
                json_t *n;
                char where[192];
                snprintf(where, sizeof where, "%s.%s", apath, key);
                s = take_accessor(r, value, where, true, &n);
                if (!s && json_object_set_new(qa, key, n))
                    s = geo_fail_oom();
            }
            if (!s && json_array_size(targets)) {
                json_t *t = json_deep_copy(targets);
                if (!t || json_object_set_new(q, "targets", t))
                    return geo_fail_oom();
                for (size_t k = 0; k < json_array_size(t) && !s; k++) {
                    json_t *target = json_array_get(t, k);
                    char tpath[128];
                    snprintf(tpath, sizeof tpath, "%s.targets[%zu]", path, k);
                    void *iter = json_object_iter(target);
                    while (iter && !s) {
                        s = renumber(r, target, json_object_iter_key(iter), tpath, true);
                        iter = json_object_iter_next(target, iter);
                    }
                }
                has_targets = true;
            }
            x->any = true;
        }
        if (has_targets) {
            const char *name = json_string_value(json_object_get(m, "name"));
            size_t at = strlen(names);
            if (at + 40 < sizeof names) {
                if (name)
                    snprintf(names + at, sizeof names - at, "%s%.32s", morphed ? ", " : "", name);
                else
                    snprintf(names + at, sizeof names - at, "%s#%zu", morphed ? ", " : "", i);
            }
            morphed++;
        }
        if (json_object_get(o, "weights"))
            x->any = true;
    }
    if (!s && morphed) {
        char text[300];
        snprintf(text, sizeof text, "morph targets of %u %s (%s)", morphed, morphed == 1 ? "mesh" : "meshes", names);
        describe_add(x, text);
    }
    return s;
}

void geo_scene_extras_destroy(geo_scene_extras *x)
{
    if (!x)
        return;
    for (uint32_t i = 0; i < x->accessor_count; i++) {
        geo_free(x->allocator, x->accessors[i].data, x->accessors[i].size);
        json_decref(x->accessors[i].json);
    }
    geo_free(x->allocator, x->accessors, x->accessor_capacity * sizeof *x->accessors);
    json_decref(x->animations);
    json_decref(x->skins);
    json_decref(x->nodes);
    json_decref(x->meshes);
    geo_free(x->allocator, x, sizeof *x);
}

static void directory_of(const char *name, char *dir, size_t size)
{
    const char *slash = strrchr(name, '/');
    size_t n = slash ? (size_t)(slash - name) : 0;
    if (slash == name)
        n = 1;
    if (n >= size)
        n = 0;
    memcpy(dir, name, n);
    dir[n] = '\0';
}

geo_status geo_scene_extras_read(const char *path, const geo_read_options *options, geo_scene_extras **out)
{
    *out = NULL;
    const geo_allocator *a = options ? options->allocator : NULL;
    uint64_t limit = options && options->memory_limit ? options->memory_limit : GEO_DEFAULT_MEMORY_LIMIT;
    if (strcmp(path, "-") == 0)
        return geo_fail(GEO_ERR_UNSUPPORTED, "standard input is read once: its animations, skins and morph targets "
                                             "are not kept");
    FILE *in = fopen(path, "rb");
    if (!in)
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    unsigned char *data = NULL;
    size_t size = 0, capacity = 0;
    geo_status s = geo_read_whole_stream(in, path, a, limit, &data, &size, &capacity);
    fclose(in);
    if (s)
        return s;
    s = geo_scene_extras_read_memory(data, size, path, options, out);
    geo_free(a, data, capacity);
    return s;
}

geo_status geo_scene_extras_read_memory(const void *bytes, size_t size, const char *path,
                                        const geo_read_options *options, geo_scene_extras **out)
{
    *out = NULL;
    const geo_allocator *a = options ? options->allocator : NULL;
    uint64_t limit = options && options->memory_limit ? options->memory_limit : GEO_DEFAULT_MEMORY_LIMIT;
    const unsigned char *data = bytes;
    geo_status s = GEO_OK;
    if (!path)
        path = "<memory>";
    geo_read_stats stats;
    memset(&stats, 0, sizeof stats);
    geo_gltf_ctx c;
    memset(&c, 0, sizeof c);
    char dir[4096];
    directory_of(path, dir, sizeof dir);
    c.name = path;
    c.base_dir = dir;
    c.allocator = a;
    c.memory_limit = limit;
    c.stats = &stats;
    const char *json = (const char *)data;
    size_t json_size = size;
    if (size >= 4 && memcmp(data, "glTF", 4) == 0) {
        c.is_glb = true;
        s = geo_gltf_parse_glb(&c, data, size, &json, &json_size);
    }
    if (!s)
        s = geo_gltf_parse_json(&c, json, json_size);
    bool wanted = false;
    if (!s) {
        json_t *root = c.root;
        wanted = json_array_size(json_object_get(root, "animations")) || json_array_size(json_object_get(root, "skins"));
        json_t *meshes = json_object_get(root, "meshes"), *nodes = json_object_get(root, "nodes");
        for (size_t i = 0; i < json_array_size(nodes) && !wanted; i++)
            wanted = json_object_get(json_array_get(nodes, i), "skin") ||
                     json_object_get(json_array_get(nodes, i), "weights");
        for (size_t i = 0; i < json_array_size(meshes) && !wanted; i++) {
            json_t *m = json_array_get(meshes, i), *prims = json_object_get(m, "primitives");
            wanted = json_object_get(m, "weights") != NULL;
            for (size_t p = 0; p < json_array_size(prims) && !wanted; p++) {
                json_t *pr = json_array_get(prims, p);
                const char *key;
                json_t *value;
                wanted = json_object_get(pr, "targets") != NULL;
                json_object_foreach(json_object_get(pr, "attributes"), key, value) wanted = wanted || is_skin_attribute(key);
            }
        }
    }
    geo_scene_extras *x = NULL;
    reader r;
    memset(&r, 0, sizeof r);
    if (!s && wanted)
        s = geo_gltf_load_buffers(&c);
    if (!s && wanted) {
        json_t *arr;
        s = geo_gltf_top_array(&c, "accessors", &arr, &c.accessor_count);
    }
    if (!s && wanted) {
        x = geo_alloc_zeroed(a, sizeof *x);
        r.local = geo_alloc_array(a, c.accessor_count + 1, sizeof *r.local);
        s = x && r.local ? GEO_OK : geo_fail_oom();
    }
    if (!s && wanted) {
        x->allocator = a;
        x->node_count = (uint32_t)json_array_size(json_object_get(c.root, "nodes"));
        x->mesh_count = (uint32_t)json_array_size(json_object_get(c.root, "meshes"));
        for (uint32_t i = 0; i < c.accessor_count; i++)
            r.local[i] = -1;
        r.c = &c;
        r.x = x;
        s = read_animations_and_skins(&r);
        if (!s)
            s = read_nodes(&r);
        if (!s)
            s = read_meshes(&r);
        x->any = x->any || x->animations || x->skins;
    }
    geo_free_array(a, r.local, c.accessor_count + 1, sizeof *r.local);
    geo_gltf_free_buffers(&c);
    if (c.root)
        json_decref(c.root);
    if (s || (x && !x->any)) {
        geo_scene_extras_destroy(x);
        return s;
    }
    *out = x;
    return GEO_OK;
}

const char *geo_scene_extras_description(const geo_scene_extras *extras)
{
    return extras->description[0] ? extras->description : "morph weights";
}

/* The extras of mesh `m`'s primitive `p` (NULL when it has none). */
static json_t *extras_primitive(const geo_scene_extras *x, uint32_t m, uint32_t p)
{
    json_t *q = json_array_get(json_object_get(json_array_get(x->meshes, m), "primitives"), p);
    json_int_t vertices = json_integer_value(json_object_get(q, "vertices"));
    return vertices >= 0 && q ? q : NULL;
}

bool geo_scene_extras_fit(const geo_scene_extras *x, const geo_scene *scene)
{
    if (!x)
        return true;
    if (x->node_count != scene->node_count)
        return false;
    if (!x->meshes) /* nothing refers to vertices (geo_scene_extras_drop_geometry) */
        return true;
    if (x->mesh_count != scene->mesh_count)
        return false;
    for (uint32_t m = 0; m < scene->mesh_count; m++) {
        const geo_scene_mesh *mesh = &scene->meshes[m];
        if (json_array_size(json_object_get(json_array_get(x->meshes, m), "primitives")) != mesh->primitive_count)
            return false;
        for (uint32_t p = 0; p < mesh->primitive_count; p++) {
            json_t *q = extras_primitive(x, m, p);
            const geo_mesh *g = mesh->primitives[p].mesh;
            if (!q)
                continue;
            /* one glTF primitive of the same vertices, in the same order */
            int kinds = (geo_mesh_triangle_count(g) > 0) + (g->line_count > 0) + (g->point_count > 0);
            if (kinds != 1 || (json_int_t)g->vertex_count != json_integer_value(json_object_get(q, "vertices")))
                return false;
        }
    }
    return true;
}

json_t *geo_scene_extras_primitive(const geo_scene_extras *x, uint32_t mesh, uint32_t primitive)
{
    return x ? extras_primitive(x, mesh, primitive) : NULL;
}

/* An animation whose every channel moves a node (translation, rotation,
 * scale) refers to no vertex: it stays right whatever the meshes become. */
static bool moves_nodes_only(json_t *animation)
{
    json_t *channels = json_object_get(animation, "channels");
    for (size_t k = 0; k < json_array_size(channels); k++) {
        const char *path = json_string_value(json_object_get(json_object_get(json_array_get(channels, k), "target"), "path"));
        if (!path || strcmp(path, "weights") == 0)
            return false;
    }
    return true;
}

bool geo_scene_extras_drop_geometry(geo_scene_extras *x, char *dropped, size_t size)
{
    if (size)
        dropped[0] = '\0';
    /* what goes, described while it is still there */
    json_t *gone = json_array(), *kept = json_array();
    for (size_t i = 0; i < json_array_size(x->animations); i++) {
        json_t *a = json_array_get(x->animations, i);
        json_array_append(moves_nodes_only(a) ? kept : gone, a);
    }
    char old[sizeof x->description];
    memcpy(old, x->description, sizeof old);
    x->description[0] = '\0';
    describe_list(x, gone, "animation of morph weights", "animations of morph weights");
    describe_list(x, x->skins, "skin", "skins");
    const char *morph = strstr(old, "morph targets of ");
    if (morph)
        describe_add(x, morph);
    if (size)
        snprintf(dropped, size, "%s", x->description[0] ? x->description : "morph weights");
    /* what stays: the node animations, their accessors renumbered from 0 */
    json_decref(x->skins);
    x->skins = NULL;
    json_decref(x->meshes);
    x->meshes = NULL;
    for (size_t i = 0; i < json_array_size(x->nodes); i++)
        json_object_clear(json_array_get(x->nodes, i));
    json_decref(x->animations);
    x->animations = json_array_size(kept) ? kept : NULL;
    if (!x->animations)
        json_decref(kept);
    json_decref(gone);
    /* the accessors the node animations use, renumbered in order of use */
    uint32_t n = x->accessor_count, used = 0;
    int32_t *map = geo_alloc_array(x->allocator, n + 1, sizeof *map);
    geo_extras_accessor *moved = geo_alloc_array(x->allocator, n + 1, sizeof *moved);
    if (!map || !moved) { /* no memory to keep them: drop them too */
        json_decref(x->animations);
        x->animations = NULL;
    }
    for (uint32_t i = 0; map && i < n; i++)
        map[i] = -1;
    for (size_t i = 0; i < json_array_size(x->animations); i++) {
        json_t *samplers = json_object_get(json_array_get(x->animations, i), "samplers");
        for (size_t k = 0; k < json_array_size(samplers); k++)
            for (int q = 0; q < 2; q++) {
                json_t *sampler = json_array_get(samplers, k);
                const char *key = q ? "output" : "input";
                json_int_t at = json_integer_value(json_object_get(sampler, key));
                if (!json_object_get(sampler, key) || at < 0 || at >= (json_int_t)n)
                    continue;
                if (map[at] < 0) {
                    map[at] = (int32_t)used;
                    moved[used++] = x->accessors[at];
                }
                json_object_set_new(sampler, key, json_integer(map[at]));
            }
    }
    for (uint32_t i = 0; i < n; i++)
        if (!map || map[i] < 0) {
            geo_free(x->allocator, x->accessors[i].data, x->accessors[i].size);
            json_decref(x->accessors[i].json);
        }
    if (moved)
        memcpy(x->accessors, moved, used * sizeof *moved);
    geo_free_array(x->allocator, map, n + 1, sizeof *map);
    geo_free_array(x->allocator, moved, n + 1, sizeof *moved);
    x->accessor_count = used;
    x->description[0] = '\0';
    describe_list(x, x->animations, "animation", "animations");
    x->any = x->animations != NULL;
    return x->any;
}
