/* Format dispatch for mesh reading and writing. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "geo/io.h"
#include "geo/scene.h"
#include "internal/draco_io.h"
#include "internal/enum_names.h"
#include "internal/error.h"
#include "internal/formats.h"
#include "internal/gltf_io.h"
#include "internal/output.h"
#include "internal/texture_files.h"

/* Indexed by geo_format from GEO_FORMAT_OBJ on (AUTO is no format's name). */
static const char *const format_names[] = {"obj", "off", "ply", "stl", "drc", "gltf", "glb"};

/* Case-insensitive, as extensions are; GEO_FORMAT_AUTO when unknown. */
static geo_format lookup_format(const char *name)
{
    for (size_t i = 0; i < GEO_COUNT_OF(format_names); i++)
        if (strcasecmp(name, format_names[i]) == 0)
            return (geo_format)(GEO_FORMAT_OBJ + i);
    return GEO_FORMAT_AUTO;
}

geo_status geo_format_from_name(const char *name, geo_format *out)
{
    geo_format f = lookup_format(name);
    if (f == GEO_FORMAT_AUTO) {
        char list[128];
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "unknown format '%s' (expected %s)", name,
                        geo_enum_list(format_names, GEO_COUNT_OF(format_names), list, sizeof list));
    }
    *out = f;
    return GEO_OK;
}

geo_format geo_format_from_path(const char *path)
{
    const char *dot = strrchr(path, '.');
    const char *slash = strrchr(path, '/');
    if (!dot || (slash && dot < slash))
        return GEO_FORMAT_AUTO;
    return lookup_format(dot + 1);
}

const char *geo_format_name(geo_format format)
{
    return format >= GEO_FORMAT_OBJ && (size_t)(format - GEO_FORMAT_OBJ) < GEO_COUNT_OF(format_names)
               ? format_names[format - GEO_FORMAT_OBJ]
               : "auto";
}

geo_read_options geo_read_options_default(void)
{
    geo_read_options o;
    memset(&o, 0, sizeof o);
    return o;
}

geo_write_options geo_write_options_default(void)
{
    geo_write_options o;
    memset(&o, 0, sizeof o);
    return o;
}

static geo_status resolve_format(geo_format requested, const char *name, geo_format *out)
{
    geo_format f = requested ? requested : geo_format_from_path(name);
    if (f == GEO_FORMAT_AUTO)
        return geo_fail(GEO_ERR_UNSUPPORTED,
                        "%s: unknown file format (use .obj, .off, .ply, .stl, .drc, .gltf or .glb)", name);
#ifndef GEO_HAVE_DRACO
    if (f == GEO_FORMAT_DRC)
        return geo_fail(GEO_ERR_UNSUPPORTED, "%s: Draco support is not built in", name);
#endif
    *out = f;
    return GEO_OK;
}

static geo_status read_stream(FILE *in, const char *name, const geo_read_options *options, geo_mesh **out,
                              geo_read_stats *stats)
{
    geo_read_options defaults = geo_read_options_default();
    geo_read_stats local;
    if (!options)
        options = &defaults;
    if (!stats)
        stats = &local;
    memset(stats, 0, sizeof *stats);
    *out = NULL;
    geo_format format = GEO_FORMAT_AUTO;
    geo_status s = resolve_format(options->format, name, &format);
    if (s)
        return s;
    stats->format = format;
    geo_mesh *mesh;
    s = geo_mesh_create(options->allocator, &mesh);
    if (s)
        return s;
    switch (format) {
    case GEO_FORMAT_OBJ: s = geo_obj_read_stream(in, name, options, mesh, stats); break;
    case GEO_FORMAT_OFF: s = geo_off_read_stream(in, name, options, mesh, stats); break;
    case GEO_FORMAT_PLY: s = geo_ply_read_stream(in, name, options, mesh, stats); break;
    case GEO_FORMAT_STL: s = geo_stl_read_stream(in, name, options, mesh, stats); break;
#ifdef GEO_HAVE_DRACO
    case GEO_FORMAT_DRC: s = geo_drc_read_stream(in, name, options, mesh, stats); break;
#endif
    case GEO_FORMAT_GLTF:
    case GEO_FORMAT_GLB: s = geo_gltf_read_stream(in, name, options, mesh, stats); break;
    default: s = geo_fail(GEO_ERR_UNSUPPORTED, "%s: unsupported format", name); break;
    }
    if (s) {
        geo_mesh_destroy(mesh);
        return s;
    }
    *out = mesh;
    return GEO_OK;
}

geo_status geo_mesh_read(const char *path, const geo_read_options *options, geo_mesh **out,
                         geo_read_stats *stats)
{
    if (strcmp(path, "-") == 0)
        return read_stream(stdin, path, options, out, stats);
    FILE *in = fopen(path, "rb");
    if (!in)
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    geo_status s = read_stream(in, path, options, out, stats);
    fclose(in);
    return s;
}

geo_status geo_mesh_read_memory(const void *data, size_t size, const char *name,
                                const geo_read_options *options, geo_mesh **out, geo_read_stats *stats)
{
    /* Some C libraries reject fmemopen of size 0: open a 1-byte buffer and
     * consume its byte so the stream reads as empty. */
    static const char empty[1] = {0};
    FILE *in = fmemopen(size ? (void *)(uintptr_t)data : (void *)(uintptr_t)empty, size ? size : 1, "rb");
    if (!in)
        return geo_fail(GEO_ERR_IO, "%s: cannot open memory stream: %s", name ? name : "<memory>",
                        strerror(errno));
    if (!size)
        fgetc(in); /* consume the placeholder byte so the stream reads as empty */
    geo_read_options o = options ? *options : geo_read_options_default();
    geo_status s = read_stream(in, name ? name : "<memory>", &o, out, stats);
    fclose(in);
    return s;
}

/* The .mtl an OBJ writer puts beside `path` ("<dir>/<stem>.mtl", the rule
 * of obj.c's mtl_path_for) replaces no existing file unannounced: a file
 * this write did not produce may be the user's own. */
static void warn_replaced_mtl(const char *path, const geo_mesh *mesh, const geo_write_options *options)
{
    if (!options->warning_hook || !mesh->material_count || options->no_materials)
        return;
    char buf[4096];
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(path, '.');
    size_t stem = (dot && (!slash || dot > slash)) ? (size_t)(dot - path) : strlen(path);
    if (stem + 5 > sizeof buf)
        return;
    memcpy(buf, path, stem);
    memcpy(buf + stem, ".mtl", 5);
    struct stat st;
    if (lstat(buf, &st) != 0)
        return;
    char message[4096 + 96];
    snprintf(message, sizeof message, "%s: replacing an existing file with the material library of %s", buf, path);
    options->warning_hook(options->warning_user, message);
}

geo_status geo_mesh_write(const char *path, const geo_mesh *mesh, const geo_write_options *options)
{
    geo_write_options defaults = geo_write_options_default();
    if (!options)
        options = &defaults;
    geo_format format = GEO_FORMAT_AUTO;
    geo_status s = resolve_format(options->format, path, &format);
    return s ? s : geo_mesh_write_format(path, mesh, options, format, NULL);
}

geo_status geo_mesh_write_format(const char *path, const geo_mesh *mesh, const geo_write_options *options,
                                 geo_format format, const struct geo_gltf_write_options *gltf)
{
    geo_status s = geo_mesh_check(mesh);
    if (!s && gltf)
        s = geo_gltf_write_options_check(gltf); /* before the output exists */
    if (s)
        return s;
    geo_output out;
    s = geo_output_open_hooked(&out, path, mesh->allocator, options->temp_file_hook, options->temp_file_user);
    if (s)
        return s;
    /* Only a file of its own gets side files: stdout and written-through
     * devices or FIFOs are streams (an OBJ there names no .mtl). */
    const char *final_path = geo_output_is_file(&out) ? path : NULL;
    if (format == GEO_FORMAT_OBJ && final_path)
        warn_replaced_mtl(path, mesh, options);
    /* Texture maps resolve from the output: copies beside it, or in a .glb
     * the image bytes (only the maps the format writes). */
    const geo_mesh *original = mesh;
    geo_mesh placed = *mesh;
    bool textured = final_path && options->source_path && !options->no_materials &&
                    (format == GEO_FORMAT_OBJ || format == GEO_FORMAT_GLTF || format == GEO_FORMAT_GLB);
    if (textured) {
        s = geo_textures_place(mesh, path, options, format == GEO_FORMAT_GLB, format != GEO_FORMAT_OBJ, &placed);
        if (s) {
            geo_output_abort(&out);
            return s;
        }
        mesh = &placed;
    }
    switch (format) {
    case GEO_FORMAT_OBJ: s = geo_obj_write_stream(out.file, final_path, mesh, options); break;
    case GEO_FORMAT_OFF: s = geo_off_write_stream(out.file, final_path, mesh, options); break;
    case GEO_FORMAT_PLY: s = geo_ply_write_stream(out.file, final_path, mesh, options); break;
    case GEO_FORMAT_STL: s = geo_stl_write_stream(out.file, final_path, mesh, options); break;
#ifdef GEO_HAVE_DRACO
    case GEO_FORMAT_DRC: s = geo_drc_write_stream(out.file, final_path, mesh, options); break;
#endif
    case GEO_FORMAT_GLTF:
    case GEO_FORMAT_GLB:
        s = geo_gltf_write_mesh_stream(out.file, final_path, mesh, options, gltf, format == GEO_FORMAT_GLB);
        break;
    default: s = geo_fail(GEO_ERR_UNSUPPORTED, "%s: unsupported format", path); break;
    }
    if (textured)
        geo_textures_release(original, &placed);
    if (s) {
        geo_output_abort(&out);
        return s;
    }
    return geo_output_commit(&out);
}
