#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "geo/draco.h"
#include "geo/io.h"
#include "geo/scene.h"

int cli_fail(const char *command, geo_status status)
{
    fprintf(stderr, "geo %s: %s\n", command, geo_last_error());
    return cli_exit_code(status);
}

int cli_usage_error(const char *command, const char *format, ...)
{
    va_list args;
    fprintf(stderr, "geo %s: ", command);
    va_start(args, format);
    vfprintf(stderr, format, args);
    va_end(args);
    fprintf(stderr, "\nTry 'geo %s --help'.\n", command);
    return CLI_EXIT_USAGE;
}

bool cli_parse_uint(const char *command, const char *option, const char *text, uint32_t min, uint32_t max,
                    uint32_t *out)
{
    char *end;
    errno = 0;
    unsigned long long v = strtoull(text, &end, 10);
    if (!*text || *end || errno || text[0] == '-' || v < min || v > max) {
        cli_usage_error(command, "%s: expected a whole number from %u to %u, got '%s'", option, min, max, text);
        return false;
    }
    *out = (uint32_t)v;
    return true;
}

bool cli_parse_memory_limit(const char *command, const char *text, uint64_t *bytes)
{
    uint32_t mb;
    if (!cli_parse_uint(command, "--memory-limit", text, 1, 1u << 20, &mb))
        return false;
    *bytes = (uint64_t)mb << 20;
    return true;
}

bool cli_parse_threads(const char *command, const char *text, uint32_t *out)
{
    return cli_parse_uint(command, "--threads", text, 0, CLI_THREADS_MAX, out);
}

bool cli_threads_default(const char *command, uint32_t *out)
{
    *out = 0;
    const char *env = getenv("GEO_THREADS");
    if (!env || !*env)
        return true;
    return cli_parse_uint(command, "GEO_THREADS", env, 0, CLI_THREADS_MAX, out);
}

bool cli_parse_float(const char *command, const char *option, const char *text, float *out)
{
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (!*text || *end || errno || !isfinite(v) || fabs(v) > 3.4e38) {
        cli_usage_error(command, "%s: expected a finite number, got '%s'", option, text);
        return false;
    }
    *out = (float)v;
    return true;
}

bool cli_parse_vec3(const char *command, const char *option, const char *text, float out[3])
{
    const char *p = text;
    for (int i = 0; i < 3; i++) {
        char *end;
        errno = 0;
        double v = strtod(p, &end);
        if (end == p || errno || !isfinite(v) || (i < 2 ? *end != ',' : *end != '\0')) {
            cli_usage_error(command, "%s: expected X,Y,Z, got '%s'", option, text);
            return false;
        }
        out[i] = (float)v;
        p = end + 1;
    }
    return true;
}

const char *cli_path(char *buf, size_t size, const char *dir, const char *name)
{
    snprintf(buf, size, "%s/%s", dir, name);
    return buf;
}

/* ---- JSON -------------------------------------------------------------- */

static void json_prefix(cli_json *j, const char *key)
{
    if (j->need_comma[j->depth])
        fputc(',', j->out);
    j->need_comma[j->depth] = true;
    if (key) {
        cli_json_key(j, key);
    }
}

static void json_escaped(FILE *out, const char *s)
{
    fputc('"', out);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            fprintf(out, "\\%c", c);
        else if (c < 0x20)
            fprintf(out, "\\u%04x", c);
        else
            fputc(c, out);
    }
    fputc('"', out);
}

void cli_json_key(cli_json *j, const char *key)
{
    json_escaped(j->out, key);
    fputc(':', j->out);
}

void cli_json_begin(cli_json *j, FILE *out)
{
    memset(j, 0, sizeof *j);
    j->out = out;
    fputc('{', out);
    j->depth = 1;
}

void cli_json_end(cli_json *j)
{
    fputs("}\n", j->out);
    fflush(j->out);
}

void cli_json_object_begin(cli_json *j, const char *key)
{
    json_prefix(j, key);
    fputc('{', j->out);
    if (j->depth < 31)
        j->depth++;
    j->need_comma[j->depth] = false;
}

void cli_json_object_end(cli_json *j)
{
    fputc('}', j->out);
    j->depth--;
}

void cli_json_array_begin(cli_json *j, const char *key)
{
    json_prefix(j, key);
    fputc('[', j->out);
    if (j->depth < 31)
        j->depth++;
    j->need_comma[j->depth] = false;
}

void cli_json_array_end(cli_json *j)
{
    fputc(']', j->out);
    j->depth--;
}

void cli_json_string(cli_json *j, const char *key, const char *value)
{
    json_prefix(j, key);
    if (value)
        json_escaped(j->out, value);
    else
        fputs("null", j->out);
}

void cli_json_number(cli_json *j, const char *key, double value)
{
    json_prefix(j, key);
    if (isfinite(value))
        fprintf(j->out, "%.17g", value);
    else
        fputs("null", j->out);
}

void cli_json_int(cli_json *j, const char *key, long long value)
{
    json_prefix(j, key);
    fprintf(j->out, "%lld", value);
}

void cli_json_bool(cli_json *j, const char *key, bool value)
{
    json_prefix(j, key);
    fputs(value ? "true" : "false", j->out);
}

void cli_json_null(cli_json *j, const char *key)
{
    json_prefix(j, key);
    fputs("null", j->out);
}

bool cli_io_option(cli_io *io, int option, const char *arg)
{
    switch (option) {
    case CLI_OPT_FROM: io->from = arg; return true;
    case CLI_OPT_TO: io->to = arg; return true;
    case 'o': io->output = arg; return true;
    case 'j': io->json = true; return true;
    case 'q': io->quiet = true; return true;
    case CLI_OPT_DRACO: io->gltf.draco = true; return true;
    case CLI_OPT_MESHOPT: io->gltf.meshopt = true; return true;
    case CLI_OPT_QUANTIZE: io->gltf.quantize = true; return true;
    case CLI_OPT_POSITION_BITS: io->gltf.position_bits = arg; return true;
    case CLI_OPT_NORMAL_BITS: io->gltf.normal_bits = arg; return true;
    case CLI_OPT_UV_BITS: io->gltf.uv_bits = arg; return true;
    case 'f':
        if (io->old_format == CLI_OLD_FORMAT_FROM)
            io->from = arg;
        else if (io->old_format == CLI_OLD_FORMAT_TO)
            io->to = arg;
        return io->old_format != CLI_OLD_FORMAT_NONE;
    }
    return false;
}

static bool is_gltf(const char *path, const char *format);

int cli_gltf_check(const char *command, const cli_io *io, const char *output)
{
    const char *flag = io->gltf.draco     ? "--draco"
                       : io->gltf.meshopt ? "--meshopt"
                       : io->gltf.quantize ? "--quantize"
                                           : NULL;
    const char *bits = io->gltf.position_bits ? "--position-bits"
                       : io->gltf.normal_bits ? "--normal-bits"
                       : io->gltf.uv_bits     ? "--uv-bits"
                                              : NULL;
    if (!flag && !bits)
        return 0;
    if (!flag)
        return cli_usage_error(command, "%s needs --draco, --meshopt or --quantize", bits);
    if (io->gltf.draco && io->gltf.meshopt)
        return cli_usage_error(command, "--draco and --meshopt are two codecs for the same data: choose one");
    if (io->gltf.draco && io->gltf.quantize)
        return cli_usage_error(command, "--quantize does not combine with --draco, which quantizes itself "
                                        "(give its bits with --position-bits, --normal-bits, --uv-bits)");
    if (!output || !is_gltf(output, io->to))
        return cli_usage_error(command, "%s needs a glTF output (.gltf or .glb, or --to gltf|glb)", flag);
    uint32_t hi = io->gltf.draco ? 30 : 16, value;
    if ((io->gltf.position_bits && !cli_parse_uint(command, "--position-bits", io->gltf.position_bits, 1, hi, &value)) ||
        (io->gltf.normal_bits && !cli_parse_uint(command, "--normal-bits", io->gltf.normal_bits, 2, hi, &value)) ||
        (io->gltf.uv_bits && !cli_parse_uint(command, "--uv-bits", io->gltf.uv_bits, 1, hi, &value)))
        return CLI_EXIT_USAGE;
    if (io->gltf.draco && !geo_draco_available()) {
        fprintf(stderr, "geo %s: --draco: Draco support is not built in (GEO_WITH_DRACO=OFF)\n", command);
        return CLI_EXIT_UNSUPPORTED;
    }
    return 0;
}

void cli_gltf_apply(const cli_io *io, geo_gltf_write_options *o)
{
    *o = geo_gltf_write_options_default();
    o->compression = io->gltf.draco     ? GEO_GLTF_COMPRESS_DRACO
                     : io->gltf.meshopt ? GEO_GLTF_COMPRESS_MESHOPT
                                        : GEO_GLTF_COMPRESS_NONE;
    o->quantize = io->gltf.quantize || io->gltf.meshopt;
    /* checked by cli_gltf_check already */
    o->position_bits = io->gltf.position_bits ? atoi(io->gltf.position_bits) : 0;
    o->normal_bits = io->gltf.normal_bits ? atoi(io->gltf.normal_bits) : 0;
    o->uv_bits = io->gltf.uv_bits ? atoi(io->gltf.uv_bits) : 0;
}

static bool gltf_packed(const geo_gltf_write_options *g)
{
    return g && (g->compression != GEO_GLTF_COMPRESS_NONE || g->quantize);
}

/* `option` names the flag the name came from in the message. */
static bool resolve_format(const char *command, const char *option, const char *format, geo_format *out)
{
    *out = GEO_FORMAT_AUTO;
    if (!format)
        return true;
    if (geo_format_from_name(format, out)) {
        cli_usage_error(command, "%s: %s", option, geo_last_error());
        return false;
    }
    return true;
}

int cli_read_mesh(const char *command, const char *path, const char *format, bool quiet, geo_mesh **out,
                  geo_read_stats *stats)
{
    return cli_read_mesh_within(command, path, format, quiet, 0, out, stats);
}

int cli_read_mesh_within(const char *command, const char *path, const char *format, bool quiet,
                         uint64_t memory_limit, geo_mesh **out, geo_read_stats *stats)
{
    geo_read_options options = geo_read_options_default();
    if (memory_limit)
        options.memory_limit = memory_limit;
    geo_read_stats local;
    if (!stats)
        stats = &local;
    if (!resolve_format(command, "--from", format, &options.format))
        return CLI_EXIT_USAGE;
    if (strcmp(path, "-") == 0 && !format)
        return cli_usage_error(command, "reading stdin needs --from");
    geo_status s = geo_mesh_read(path, &options, out, stats);
    if (s)
        return cli_fail(command, s);
    if (!quiet) {
        uint32_t shown = stats->warning_count < GEO_MAX_WARNINGS ? stats->warning_count : GEO_MAX_WARNINGS;
        for (uint32_t i = 0; i < shown; i++)
            fprintf(stderr, "geo %s: warning: %s\n", command, stats->warnings[i]);
        if (stats->warning_count > shown)
            fprintf(stderr, "geo %s: %u more warnings\n", command, stats->warning_count - shown);
    }
    return CLI_EXIT_OK;
}

/* The library's write warnings (a replaced side file), on stderr. */
static void print_write_warning(void *user, const char *message)
{
    fprintf(stderr, "geo %s: warning: %s\n", (const char *)user, message);
}

/* The options every write of the CLI takes: temporary files tracked (for
 * SIGINT), warnings printed, --to resolved, stdout only with --to. Returns
 * 0, or the exit code after printing why. */
static int write_options(const char *command, const char *path, const char *format, const geo_write_options *options,
                         geo_write_options *o)
{
    *o = options ? *options : geo_write_options_default();
    if (!o->temp_file_hook)
        o->temp_file_hook = cli_track_temp_file;
    if (!o->warning_hook) {
        o->warning_hook = print_write_warning;
        o->warning_user = (void *)(uintptr_t)command;
    }
    if (format && !resolve_format(command, "--to", format, &o->format))
        return CLI_EXIT_USAGE;
    if (strcmp(path, "-") == 0 && o->format == GEO_FORMAT_AUTO)
        return cli_usage_error(command, "writing stdout needs --to");
    return 0;
}

int cli_write_mesh(const char *command, const char *path, const char *format, const geo_mesh *mesh,
                   const geo_write_options *options)
{
    return cli_write_mesh_gltf(command, path, format, mesh, options, NULL);
}

int cli_write_mesh_gltf(const char *command, const char *path, const char *format, const geo_mesh *mesh,
                        const geo_write_options *options, const geo_gltf_write_options *gltf)
{
    geo_write_options o;
    int rc = write_options(command, path, format, options, &o);
    if (rc)
        return rc;
    geo_status s = gltf_packed(gltf) ? geo_mesh_write_gltf(path, mesh, &o, gltf) : geo_mesh_write(path, mesh, &o);
    return s ? cli_fail(command, s) : CLI_EXIT_OK;
}

int cli_mesh_filter_read(const char *command, const cli_io *io, int operand_count, char **operands,
                         geo_mesh **in)
{
    if (operand_count != 1)
        return cli_usage_error(command, "expected exactly one input file");
    if (!io->output)
        return cli_usage_error(command, "-o is required");
    return cli_read_mesh_within(command, operands[0], io->from, io->quiet || io->json, io->read_memory_limit, in,
                                NULL);
}

int cli_mesh_filter_write(const char *command, const cli_io *io, geo_mesh *out)
{
    /* texture maps are relative to the input: the output gets copies of the images they name */
    geo_write_options o = geo_write_options_default();
    o.source_path = io->input && strcmp(io->input, "-") ? io->input : NULL;
    int rc = cli_write_mesh(command, io->output, io->to, out, &o);
    geo_mesh_destroy(out);
    return rc;
}

/* ---- glTF scenes --------------------------------------------------------- */

static bool is_gltf(const char *path, const char *format)
{
    geo_format f = GEO_FORMAT_AUTO;
    if (format) {
        if (geo_format_from_name(format, &f))
            return false; /* the command's own reading reports the bad name */
    } else if (path) {
        f = geo_format_from_path(path);
    }
    return f == GEO_FORMAT_GLTF || f == GEO_FORMAT_GLB;
}

bool cli_scene_route(const char *input, const char *from, const char *output, const char *to)
{
    return is_gltf(input, from) && is_gltf(output, to);
}

/* The reader's notes on what geo_scene does not hold; on the scene path
 * cli_scene_extras says whether they are kept or dropped, by name. */
static bool is_extras_note(const char *w)
{
    return strstr(w, "animations are not read") || strstr(w, "skins are not read") ||
           strstr(w, "skin and morph weights are not read") || strstr(w, "morph targets are not read");
}

int cli_read_scene(const char *command, const char *path, const char *format, bool quiet, uint64_t memory_limit,
                   geo_scene **out)
{
    geo_read_options options = geo_read_options_default();
    if (memory_limit)
        options.memory_limit = memory_limit;
    if (!resolve_format(command, "--from", format, &options.format))
        return CLI_EXIT_USAGE;
    if (strcmp(path, "-") == 0 && !format)
        return cli_usage_error(command, "reading stdin needs --from");
    geo_read_stats stats;
    geo_status s = geo_scene_read(path, &options, out, &stats);
    if (s)
        return cli_fail(command, s);
    uint32_t shown = stats.warning_count < GEO_MAX_WARNINGS ? stats.warning_count : GEO_MAX_WARNINGS;
    for (uint32_t i = 0; i < shown && !quiet; i++)
        if (!is_extras_note(stats.warnings[i]) || strcmp(path, "-") == 0) /* stdin is not read twice */
            fprintf(stderr, "geo %s: warning: %s\n", command, stats.warnings[i]);
    if (!quiet && stats.warning_count > shown)
        fprintf(stderr, "geo %s: %u more warnings\n", command, stats.warning_count - shown);
    return CLI_EXIT_OK;
}

int cli_scene_each_primitive(const char *command, geo_scene *scene, cli_primitive_fn fn, void *user,
                             cli_scene_counts *counts)
{
    memset(counts, 0, sizeof *counts);
    counts->meshes = scene->mesh_count;
    for (uint32_t i = 0; i < scene->mesh_count; i++) {
        geo_scene_mesh *mesh = &scene->meshes[i];
        for (uint32_t p = 0; p < mesh->primitive_count; p++) {
            geo_scene_primitive *pr = &mesh->primitives[p];
            counts->primitives++;
            if (!pr->mesh || !pr->mesh->face_count)
                continue;
            counts->triangles_in += geo_mesh_triangle_count(pr->mesh);
            counts->vertices_in += pr->mesh->vertex_count;
            geo_status s = fn(pr->mesh, counts->processed, user);
            if (s) {
                char message[1024];
                snprintf(message, sizeof message, "%s", geo_last_error());
                fprintf(stderr, "geo %s: meshes[%u].primitives[%u]%s%s: %s\n", command, i, p,
                        mesh->name ? " " : "", mesh->name ? mesh->name : "", message);
                return cli_exit_code(s);
            }
            pr->vertex_source = GEO_SCENE_NONE; /* its vertices are its own now */
            counts->processed++;
            counts->triangles_out += geo_mesh_triangle_count(pr->mesh);
            counts->vertices_out += pr->mesh->vertex_count;
        }
    }
    return CLI_EXIT_OK;
}

void cli_scene_extras(const char *command, const char *input, bool keep, bool quiet, geo_scene_extras **out)
{
    *out = NULL;
    geo_scene_extras *x = NULL;
    geo_status s = strcmp(input, "-") ? geo_scene_extras_read(input, NULL, &x) : GEO_OK;
    if (s) {
        if (!quiet)
            fprintf(stderr, "geo %s: warning: animations, skins and morph targets dropped: %s\n", command,
                    geo_last_error());
        return;
    }
    if (x && !keep) {
        char dropped[600];
        bool left = geo_scene_extras_drop_geometry(x, dropped, sizeof dropped);
        if (!quiet && dropped[0])
            fprintf(stderr, "geo %s: warning: dropped %s: the geometry they refer to changes%s%s\n", command,
                    dropped, left ? "; kept " : "", left ? geo_scene_extras_description(x) : "");
        if (!left) {
            geo_scene_extras_destroy(x);
            return;
        }
    }
    *out = x;
}

int cli_write_scene(const char *command, const char *path, const char *format, const geo_scene *scene,
                    const geo_scene_extras *extras, const geo_write_options *options)
{
    return cli_write_scene_gltf(command, path, format, scene, extras, options, NULL);
}

int cli_write_scene_from(const char *command, const char *input, const char *output, const cli_io *io,
                         const geo_scene *scene, const geo_scene_extras *extras, const geo_write_options *options)
{
    geo_write_options o = options ? *options : geo_write_options_default();
    o.source_path = strcmp(input, "-") ? input : NULL;
    geo_gltf_write_options go;
    cli_gltf_apply(io, &go);
    return cli_write_scene_gltf(command, output, io->to, scene, extras, &o, &go);
}

int cli_write_scene_gltf(const char *command, const char *path, const char *format, const geo_scene *scene,
                         const geo_scene_extras *extras, const geo_write_options *options,
                         const geo_gltf_write_options *gltf)
{
    geo_write_options o;
    int rc = write_options(command, path, format, options, &o);
    if (rc)
        return rc;
    if (extras && !geo_scene_extras_fit(extras, scene)) {
        fprintf(stderr, "geo %s: warning: dropped %s: the geometry they refer to changed\n", command,
                geo_scene_extras_description(extras));
        extras = NULL;
    }
    geo_status s = geo_scene_write_gltf(path, scene, extras, &o, gltf);
    return s ? cli_fail(command, s) : CLI_EXIT_OK;
}

bool cli_executable_dir(char *buf, size_t size)
{
    ssize_t n = readlink("/proc/self/exe", buf, size - 1);
    if (n <= 0 || (size_t)n >= size - 1)
        return false;
    buf[n] = '\0';
    char *slash = strrchr(buf, '/');
    if (!slash)
        return false;
    *slash = '\0';
    return true;
}
