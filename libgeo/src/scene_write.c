/* geo_scene_write: a scene as .gltf or .glb, atomically, with its images
 * made to resolve from the output (the policy of geo_write_options'
 * source_path, geo/io.h): a .glb embeds every image's bytes (files read
 * against the source's directory), a .gltf names files beside it (bytes
 * from the scene written there, files copied there), each under a plain
 * name that never replaces a different file. The bytes are never decoded
 * or re-encoded. The glTF itself is gltf_write.c's. Built with GEO_WITH_GLTF
 * (gltf_missing.c otherwise). */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "geo/scene.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/gltf_io.h"
#include "internal/output.h"
#include "internal/texture_files.h"

#define PATH_BYTES 4096

static void warn(const geo_write_options *o, const char *message)
{
    if (o->warning_hook)
        o->warning_hook(o->warning_user, message);
}


/* Every cross reference in range, so the file written is valid glTF. */
static geo_status check_scene(const char *path, const geo_scene *sc)
{
    for (uint32_t i = 0; i < sc->node_count; i++) {
        const geo_scene_node *n = &sc->nodes[i];
        if (n->mesh >= 0 && (uint32_t)n->mesh >= sc->mesh_count)
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: nodes[%u]: mesh %d of %u", path, i, n->mesh,
                            sc->mesh_count);
        for (uint32_t k = 0; k < n->child_count; k++)
            if (n->children[k] >= sc->node_count || n->children[k] == i)
                return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: nodes[%u]: child %u of %u nodes", path, i,
                                n->children[k], sc->node_count);
    }
    for (uint32_t i = 0; i < sc->scene_count; i++)
        for (uint32_t k = 0; k < sc->scenes[i].node_count; k++)
            if (sc->scenes[i].nodes[k] >= sc->node_count)
                return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: scenes[%u]: node %u of %u", path, i,
                                sc->scenes[i].nodes[k], sc->node_count);
    for (uint32_t i = 0; i < sc->mesh_count; i++)
        for (uint32_t p = 0; p < sc->meshes[i].primitive_count; p++) {
            const geo_scene_primitive *pr = &sc->meshes[i].primitives[p];
            if (!pr->mesh)
                return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: meshes[%u].primitives[%u]: no mesh", path, i, p);
            geo_status s = geo_mesh_check(pr->mesh);
            if (s)
                return s;
        }
    for (uint32_t i = 0; i < sc->texture_count; i++)
        if (sc->textures[i].image >= 0 && (uint32_t)sc->textures[i].image >= sc->image_count)
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: textures[%u]: image %d of %u", path, i,
                            sc->textures[i].image, sc->image_count);
    return GEO_OK;
}

static bool file_holds(const char *file, const unsigned char *data, size_t size)
{
    struct stat st;
    if (stat(file, &st) != 0 || !S_ISREG(st.st_mode) || (uint64_t)st.st_size != (uint64_t)size)
        return false;
    FILE *in = fopen(file, "rb");
    if (!in)
        return false;
    unsigned char buf[8192];
    size_t at = 0, n;
    bool same = true;
    while (same && (n = fread(buf, 1, sizeof buf, in)) > 0) {
        same = at + n <= size && memcmp(buf, data + at, n) == 0;
        at += n;
    }
    fclose(in);
    return same && at == size;
}

static geo_status write_file(const char *file, const unsigned char *data, size_t size, const geo_allocator *a,
                             const geo_write_options *o)
{
    geo_output out;
    geo_status s = geo_output_open_hooked(&out, file, a, o->temp_file_hook, o->temp_file_user);
    if (s)
        return s;
    if (size && fwrite(data, 1, size, out.file) != size) {
        geo_output_abort(&out);
        return geo_fail(GEO_ERR_IO, "%s: write failed", file);
    }
    return geo_output_commit(&out);
}

/* geo_texture_free_name's test for image bytes: dest holds them. */
typedef struct bytes_wanted {
    const unsigned char *data;
    size_t size;
} bytes_wanted;

static bool holds_bytes(const char *dest, const void *user)
{
    const bytes_wanted *w = user;
    return file_holds(dest, w->data, w->size);
}

/* The name the image's bytes get beside `out_path`: `wanted` made plain,
 * with the extension of its MIME type when it has none; the same bytes
 * there already are shared, a different file gives a numbered name. */
static geo_status place_bytes(const char *out_path, const char *wanted, const char *mime, const unsigned char *data,
                              size_t size, const geo_allocator *a, const geo_write_options *o, char **result)
{
    char name[256], dest[PATH_BYTES * 2], message[PATH_BYTES * 3];
    geo_texture_sanitized_base(wanted, name, sizeof name - 8);
    if (!mime)
        mime = geo_gltf_image_mime(data, size);
    if (!strchr(name, '.') && mime)
        strcat(name, strcmp(mime, "image/jpeg") == 0 ? ".jpg" : strcmp(mime, "image/png") == 0 ? ".png" : "");
    snprintf(message, sizeof message, "image %s", wanted);
    const bytes_wanted want = {data, size};
    char candidate[300];
    bool exists;
    geo_status s = geo_texture_free_name(out_path, name, holds_bytes, &want, message, o, candidate, sizeof candidate,
                                         dest, sizeof dest, &exists);
    if (!s && !exists)
        s = write_file(dest, data, size, a, o);
    if (s)
        return s;
    *result = geo_strdup(a, candidate);
    return *result ? GEO_OK : geo_fail_oom();
}

/* An external image's file, found against the source's directory: its
 * bytes into *data, or NULL (with a warning) when it is not there. */
static geo_status read_source_image(const geo_scene_image *im, const geo_write_options *o, const geo_allocator *a,
                                    unsigned char **data, size_t *size)
{
    char rel[PATH_BYTES], src[PATH_BYTES * 2], message[PATH_BYTES * 4];
    snprintf(rel, sizeof rel, "%s", im->uri);
    geo_texture_percent_decode(rel);
    geo_texture_source_file(o->source_path, rel, src, sizeof src);
    struct stat st;
    *data = NULL;
    *size = 0;
    if (stat(src, &st) != 0 || !S_ISREG(st.st_mode)) {
        snprintf(message, sizeof message, "texture '%s' not found (as %s): left out", im->uri, src);
        warn(o, message);
        return GEO_OK;
    }
    return geo_gltf_read_image_file(a, src, data, size);
}

typedef struct placed_images {
    geo_scene_image *images;
    unsigned char **owned_data; /* bytes read here, per image */
    size_t *owned_size;
    char **owned_uri; /* names given here, per image */
    uint32_t count;
} placed_images;

static void placed_free(placed_images *p, const geo_allocator *a)
{
    for (uint32_t i = 0; i < p->count; i++) {
        if (p->owned_data)
            geo_free(a, p->owned_data[i], p->owned_size[i] ? p->owned_size[i] : 1);
        if (p->owned_uri)
            geo_strfree(a, p->owned_uri[i]);
    }
    geo_free_array(a, p->images, p->count, sizeof *p->images);
    geo_free_array(a, p->owned_data, p->count, sizeof *p->owned_data);
    geo_free_array(a, p->owned_size, p->count, sizeof *p->owned_size);
    geo_free_array(a, p->owned_uri, p->count, sizeof *p->owned_uri);
}

/* The images as the output refers to them (`final_path` NULL: a stream,
 * which gets no side files). */
static geo_status place_images(const geo_scene *sc, const char *final_path, bool glb, const geo_write_options *o,
                               placed_images *p)
{
    const geo_allocator *a = sc->allocator;
    memset(p, 0, sizeof *p);
    if (!sc->image_count)
        return GEO_OK;
    p->images = geo_alloc_array(a, sc->image_count, sizeof *p->images);
    p->owned_data = geo_alloc_zeroed(a, geo_array_bytes(sc->image_count, sizeof *p->owned_data));
    p->owned_size = geo_alloc_zeroed(a, geo_array_bytes(sc->image_count, sizeof *p->owned_size));
    p->owned_uri = geo_alloc_zeroed(a, geo_array_bytes(sc->image_count, sizeof *p->owned_uri));
    if (!p->images || !p->owned_data || !p->owned_size || !p->owned_uri) {
        p->count = 0;
        placed_free(p, a);
        return geo_fail_oom();
    }
    p->count = sc->image_count;
    geo_status s = GEO_OK;
    for (uint32_t i = 0; i < sc->image_count && !s; i++) {
        const geo_scene_image *im = &sc->images[i];
        geo_scene_image *out = &p->images[i];
        *out = *im;
        const unsigned char *bytes = im->data;
        size_t size = im->size;
        if (!bytes && im->uri && o->source_path && final_path && strncmp(im->uri, "data:", 5) != 0) {
            s = read_source_image(im, o, a, &p->owned_data[i], &p->owned_size[i]);
            bytes = p->owned_data[i];
            size = p->owned_size[i];
            if (!s && !bytes) { /* not found: left out */
                out->uri = NULL;
                continue;
            }
        }
        if (s || !bytes)
            continue;
        if (glb || !final_path) {
            out->data = (unsigned char *)bytes;
            out->size = size;
            out->uri = NULL;
            continue;
        }
        /* a .gltf file: the bytes as a file beside it */
        char wanted[64];
        const char *from = im->uri ? im->uri : im->name;
        if (!from) {
            snprintf(wanted, sizeof wanted, "image%u", i);
            from = wanted;
        }
        s = place_bytes(final_path, from, im->mime_type, bytes, size, a, o, &p->owned_uri[i]);
        if (!s) {
            out->uri = p->owned_uri[i];
            out->data = NULL;
            out->size = 0;
        }
    }
    return s;
}

geo_status geo_scene_write(const char *path, const geo_scene *scene, const geo_write_options *options)
{
    return geo_scene_write_extras(path, scene, NULL, options);
}

geo_status geo_scene_write_extras(const char *path, const geo_scene *scene, const geo_scene_extras *extras,
                                  const geo_write_options *options)
{
    return geo_scene_write_gltf(path, scene, extras, options, NULL);
}

geo_status geo_scene_write_gltf(const char *path, const geo_scene *scene, const geo_scene_extras *extras,
                                const geo_write_options *options, const geo_gltf_write_options *gltf)
{
    geo_write_options defaults = geo_write_options_default();
    if (!options)
        options = &defaults;
    geo_format format = options->format ? options->format : geo_format_from_path(path);
    if (format != GEO_FORMAT_GLTF && format != GEO_FORMAT_GLB)
        return geo_fail(GEO_ERR_UNSUPPORTED, "%s: scenes are written as .gltf or .glb (other formats take the "
                                             "scene flattened, geo_scene_flatten)",
                        path);
    geo_status s = check_scene(path, scene);
    if (!s && gltf)
        s = geo_gltf_write_options_check(gltf); /* before the output exists */
    if (s)
        return s;
    if (!geo_scene_extras_fit(extras, scene))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: the scene's nodes, meshes or primitives are not the ones "
                                                  "its animations, skins and morph targets were read with",
                        path);
    geo_output out;
    s = geo_output_open_hooked(&out, path, scene->allocator, options->temp_file_hook, options->temp_file_user);
    if (s)
        return s;
    const char *final_path = geo_output_is_file(&out) ? path : NULL;
    bool glb = format == GEO_FORMAT_GLB;
    placed_images placed;
    geo_scene view = *scene;
    s = options->no_materials ? (memset(&placed, 0, sizeof placed), GEO_OK)
                              : place_images(scene, final_path, glb, options, &placed);
    if (!s && placed.images)
        view.images = placed.images;
    if (!s)
        s = geo_gltf_write_scene_stream(out.file, final_path, &view, extras, options, gltf, glb);
    placed_free(&placed, scene->allocator);
    if (s) {
        geo_output_abort(&out);
        return s;
    }
    return geo_output_commit(&out);
}
