/* Texture maps of a mesh being written, made to resolve from the output: a
 * map is a path relative to the file the mesh came from (as OBJ's map_Kd or
 * a glTF image URI has it), so copied verbatim into an output elsewhere it
 * names nothing. Each image is found against the input's directory and
 * copied beside the output under its sanitized base name (atomically, like
 * every output), or embedded in a .glb by the glTF writer. The copy never
 * goes outside the output's directory and never replaces a different file:
 * the same bytes there are shared, other bytes give a numbered name. */
#define _POSIX_C_SOURCE 200809L
#include "internal/texture_files.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/output.h"

#define PATH_BYTES 4096

static void warn(const geo_write_options *o, const char *message)
{
    if (o->warning_hook)
        o->warning_hook(o->warning_user, message);
}

size_t geo_texture_dir_length(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? (size_t)(slash - path) + 1 : 0;
}

const char *geo_texture_source_file(const char *source_path, const char *rel, char *src, size_t size)
{
    while (rel[0] == '.' && rel[1] == '/')
        rel += 2;
    if (rel[0] == '/')
        snprintf(src, size, "%s", rel);
    else
        snprintf(src, size, "%.*s%s", (int)geo_texture_dir_length(source_path), source_path, rel);
    return rel;
}

void geo_texture_file(const char *model_path, const char *map, bool uri, char *out, size_t size)
{
    char rel[PATH_BYTES];
    snprintf(rel, sizeof rel, "%s", map);
    for (char *p = rel; *p; p++)
        if (*p == '\\') /* Windows exporters (3ds Max's `.\\wal67ar_small.jpg`) */
            *p = '/';
    if (uri)
        geo_texture_percent_decode(rel);
    geo_texture_source_file(model_path ? model_path : "", rel, out, size);
}

geo_status geo_texture_free_name(const char *out_path, const char *name, bool (*holds)(const char *dest, const void *user),
                                 const void *user, const char *what, const geo_write_options *o, char *candidate,
                                 size_t candidate_size, char *dest, size_t dest_size, bool *exists)
{
    const char *dot = strrchr(name, '.');
    int stem = dot && dot > name ? (int)(dot - name) : (int)strlen(name);
    size_t dir = geo_texture_dir_length(out_path);
    for (int attempt = 0; attempt < 1000; attempt++) {
        if (attempt)
            snprintf(candidate, candidate_size, "%.*s-%d%s", stem, name, attempt, name + stem);
        else
            snprintf(candidate, candidate_size, "%s", name);
        snprintf(dest, dest_size, "%.*s%s", (int)dir, out_path, candidate);
        struct stat st;
        *exists = lstat(dest, &st) == 0;
        if (*exists && !(S_ISREG(st.st_mode) && holds(dest, user))) {
            if (!attempt) {
                char message[PATH_BYTES * 5];
                snprintf(message, sizeof message, "%s exists and is not %s: the copy gets another name", dest, what);
                warn(o, message);
            }
            continue;
        }
        return GEO_OK;
    }
    return geo_fail(GEO_ERR_IO, "%s: no free name for %s", out_path, what);
}

/* True when the two files hold the same bytes (or are the same file). */
static bool same_content(const char *a, const char *b)
{
    struct stat sa, sb;
    if (stat(a, &sa) != 0 || stat(b, &sb) != 0)
        return false;
    if (sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino)
        return true;
    if (sa.st_size != sb.st_size)
        return false;
    FILE *fa = fopen(a, "rb"), *fb = fopen(b, "rb");
    bool same = fa && fb;
    unsigned char ba[8192], bb[8192];
    while (same) {
        size_t na = fread(ba, 1, sizeof ba, fa), nb = fread(bb, 1, sizeof bb, fb);
        same = na == nb && memcmp(ba, bb, na) == 0;
        if (na < sizeof ba)
            break;
    }
    if (fa)
        fclose(fa);
    if (fb)
        fclose(fb);
    return same;
}

/* geo_texture_free_name's test for a copy: dest holds the bytes of file `user`. */
static bool holds_copy_of(const char *dest, const void *user)
{
    return same_content(user, dest);
}

static geo_status copy_file(const char *from, const char *to, const geo_allocator *a, const geo_write_options *o)
{
    FILE *in = fopen(from, "rb");
    if (!in)
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", from, strerror(errno));
    geo_output out;
    geo_status s = geo_output_open_hooked(&out, to, a, o->temp_file_hook, o->temp_file_user);
    if (s) {
        fclose(in);
        return s;
    }
    unsigned char buf[65536];
    size_t n;
    while (!s && (n = fread(buf, 1, sizeof buf, in)) > 0)
        if (fwrite(buf, 1, n, out.file) != n)
            s = geo_fail(GEO_ERR_IO, "%s: write failed: %s", to, strerror(errno));
    if (!s && ferror(in))
        s = geo_fail(GEO_ERR_IO, "%s: read failed", from);
    fclose(in);
    if (s) {
        geo_output_abort(&out);
        return s;
    }
    return geo_output_commit(&out);
}

static int hex_value(char c)
{
    return c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
}

void geo_texture_percent_decode(char *text)
{
    char *o = text;
    for (const char *p = text; *p; p++) {
        int hi, lo;
        if (p[0] == '%' && (hi = hex_value(p[1])) >= 0 && (lo = hex_value(p[2])) >= 0 && (hi || lo)) {
            *o++ = (char)(hi << 4 | lo);
            p += 2;
        } else {
            *o++ = *p;
        }
    }
    *o = '\0';
}

/* The map's base name with every byte but [A-Za-z0-9._-] as '_' and no
 * leading dot, so it is one plain file name in the output's directory and
 * needs no quoting in MTL nor escaping in a URI. */
void geo_texture_sanitized_base(const char *map, char *out, size_t size)
{
    const char *base = map;
    for (const char *p = map; *p; p++)
        if (*p == '/' || *p == '\\')
            base = p + 1;
    size_t o = 0;
    for (const unsigned char *p = (const unsigned char *)base; *p && o + 2 < size; p++) {
        bool plain = (*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') ||
                     *p == '-' || *p == '_' || (*p == '.' && o > 0);
        out[o++] = plain ? (char)*p : '_';
    }
    out[o] = '\0';
    if (!o)
        snprintf(out, size, "texture");
}

/* The reference the output gets for `map` into *result: NULL keeps the map
 * as it is (not found, or for a .glb not embeddable), else a new string. */
static geo_status place_map(const char *map, const char *out_path, const geo_write_options *o, bool embed,
                            bool gltf, const geo_allocator *a, char **result, bool *drop)
{
    *result = NULL;
    *drop = false;
    char src[PATH_BYTES * 2], message[PATH_BYTES * 5];
    size_t sl = strlen(o->source_path);
    bool uri = (sl > 5 && strcmp(o->source_path + sl - 5, ".gltf") == 0) ||
               (sl > 4 && strcmp(o->source_path + sl - 4, ".glb") == 0);
    geo_texture_file(o->source_path, map, uri, src, sizeof src); /* a glTF image URI is percent-encoded */
    struct stat st;
    if (stat(src, &st) != 0 || !S_ISREG(st.st_mode)) {
        /* MTL readers pass over a map they cannot open; in glTF an image
         * that does not resolve makes the file invalid */
        snprintf(message, sizeof message, "texture '%s' not found (as %s): %s", map, src,
                 gltf ? "left out" : "the reference is kept as written");
        warn(o, message);
        *drop = gltf;
        return GEO_OK;
    }
    if (embed) {
        *result = geo_strdup(a, src);
        return *result ? GEO_OK : geo_fail_oom();
    }
    char name[256], dest[PATH_BYTES * 2], candidate[300];
    geo_texture_sanitized_base(src, name, sizeof name); /* src's base name is the map's */
    snprintf(message, sizeof message, "texture %s", src);
    bool exists;
    geo_status s = geo_texture_free_name(out_path, name, holds_copy_of, src, message, o, candidate, sizeof candidate,
                                         dest, sizeof dest, &exists);
    if (!s && !exists)
        s = copy_file(src, dest, a, o);
    if (s)
        return s;
    *result = geo_strdup(a, candidate);
    return *result ? GEO_OK : geo_fail_oom();
}

geo_status geo_textures_place(const geo_mesh *mesh, const char *out_path, const geo_write_options *options,
                              bool embed, bool gltf, geo_mesh *view)
{
    *view = *mesh;
    if (!mesh->material_count || !options->source_path)
        return GEO_OK;
    const geo_allocator *a = mesh->allocator;
    geo_material *copy = geo_alloc_array(a, mesh->material_count, sizeof *copy);
    if (!copy)
        return geo_fail_oom();
    memcpy(copy, mesh->materials, mesh->material_count * sizeof *copy);
    view->materials = copy;
    geo_status s = GEO_OK;
    for (uint32_t i = 0; i < mesh->material_count && !s; i++) {
        char **maps[] = {&copy[i].map_diffuse, &copy[i].map_ambient, &copy[i].map_specular,
                         &copy[i].map_shininess, &copy[i].map_opacity, &copy[i].map_bump};
        for (size_t k = 0; k < sizeof maps / sizeof *maps && !s; k++) {
            /* glTF has only the base colour and normal maps of these */
            if (!*maps[k] || (gltf && maps[k] != &copy[i].map_diffuse && maps[k] != &copy[i].map_bump))
                continue;
            char *placed;
            bool drop;
            s = place_map(*maps[k], out_path, options, embed, gltf, a, &placed, &drop);
            if (placed)
                *maps[k] = placed;
            else if (drop)
                *maps[k] = NULL;
        }
    }
    if (s)
        geo_textures_release(mesh, view);
    return s;
}

void geo_textures_release(const geo_mesh *mesh, geo_mesh *view)
{
    if (view->materials == mesh->materials)
        return;
    for (uint32_t i = 0; i < mesh->material_count; i++) {
        const geo_material *m = &mesh->materials[i];
        geo_material *v = &view->materials[i];
        char *own[] = {v->map_diffuse, v->map_ambient, v->map_specular, v->map_shininess, v->map_opacity,
                       v->map_bump};
        const char *orig[] = {m->map_diffuse, m->map_ambient, m->map_specular, m->map_shininess, m->map_opacity,
                              m->map_bump};
        for (size_t k = 0; k < sizeof own / sizeof *own; k++)
            if (own[k] && own[k] != orig[k])
                geo_strfree(mesh->allocator, own[k]);
    }
    geo_free_array(mesh->allocator, view->materials, mesh->material_count, sizeof *view->materials);
    view->materials = mesh->materials;
}
