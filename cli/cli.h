/* Shared pieces of the `geo` subcommands: exit codes, error reporting,
 * argument parsing and a small JSON writer for --json output. */
#ifndef GEO_CLI_H
#define GEO_CLI_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "geo/core.h"

#include "exit_codes.h" /* CLI_EXIT_*, cli_exit_code(): shared with geo-view */

typedef struct geo_cli_command {
    const char *name;
    const char *summary; /* one line for `geo --help` */
    /* argv[0] is the subcommand's name; getopt state is reset before the call. */
    int (*run)(int argc, char **argv);
    /* Optional: adds this command's examples to `geo demo`, writing files into
     * `dir` and describing each on `log` ("name: what it shows"). */
    int (*demo)(const char *dir, FILE *log);
} geo_cli_command;

/* Prints "geo NAME: <geo_last_error()>" on stderr and returns the exit code for `status`. */
int cli_fail(const char *command, geo_status status);
/* Prints "geo NAME: message" and a hint to use --help; returns CLI_EXIT_USAGE. */
int cli_usage_error(const char *command, const char *format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Strict number parsing for option values: the whole string must be a finite
 * number in range, else a usage error is printed naming the option. */
bool cli_parse_uint(const char *command, const char *option, const char *text, uint32_t min, uint32_t max,
                    uint32_t *out);
bool cli_parse_float(const char *command, const char *option, const char *text, float *out);
/* "X,Y,Z" */
bool cli_parse_vec3(const char *command, const char *option, const char *text, float out[3]);

/* Joins dir and name into buf ("dir/name"). */
const char *cli_path(char *buf, size_t size, const char *dir, const char *name);

/* Minimal streaming JSON writer: keys and values in order, commas handled. */
typedef struct cli_json {
    FILE *out;
    int depth;
    bool need_comma[32];
} cli_json;
void cli_json_begin(cli_json *j, FILE *out);   /* opens the top-level object */
void cli_json_end(cli_json *j);                /* closes it and writes a newline */
void cli_json_key(cli_json *j, const char *key);
void cli_json_object_begin(cli_json *j, const char *key); /* key may be NULL inside arrays */
void cli_json_object_end(cli_json *j);
void cli_json_array_begin(cli_json *j, const char *key);
void cli_json_array_end(cli_json *j);
void cli_json_string(cli_json *j, const char *key, const char *value);
void cli_json_number(cli_json *j, const char *key, double value); /* non-finite → null */
void cli_json_int(cli_json *j, const char *key, long long value);
void cli_json_bool(cli_json *j, const char *key, bool value);
void cli_json_null(cli_json *j, const char *key);

/* ---- the options every subcommand spells the same way -------------------
 * --from FMT        input mesh format  (every command that reads a mesh)
 * --to FMT          output mesh format (every command that writes one)
 * -o, --output OUT  the output; --json statistics on stdout; -q, --quiet
 * A command puts the CLI_LONGOPT_* entries it takes in its getopt_long
 * table, the CLI_HELP_* lines in its --help, and hands every option to
 * cli_io_option() before its own switch. Their getopt_long values are
 * CLI_OPT_FROM, CLI_OPT_TO, 'o', 'j', 'q' and 'f' (the old --format). */
enum { CLI_OPT_FROM = 0x1000, CLI_OPT_TO };

/* What a command's --format meant before --from and --to existed: kept so
 * scripts written then still work. */
typedef enum cli_old_format {
    CLI_OLD_FORMAT_NONE = 0, /* the command never had --format */
    CLI_OLD_FORMAT_FROM,     /* it was the input format */
    CLI_OLD_FORMAT_TO        /* it was the output format (geo shape) */
} cli_old_format;

typedef struct cli_io {
    const char *from, *to, *output;
    bool json, quiet;
    cli_old_format old_format; /* set by the command before parsing */
    /* the reader's geo_read_options.memory_limit for cli_mesh_filter_read
     * (a command's --memory-limit), 0: the reader's default */
    uint64_t read_memory_limit;
    /* the mesh read by cli_mesh_filter_read ("-" for stdin), whose directory
     * the texture maps of the written mesh are relative to */
    const char *input;
    /* glTF compression flags as given (CLI_LONGOPT_GLTF), checked by
     * cli_gltf_check and handed to the writer by cli_gltf_apply */
    struct {
        bool draco, meshopt, quantize;
        const char *position_bits, *normal_bits, *uv_bits;
    } gltf;
} cli_io;

#define CLI_LONGOPT_FROM {"from", required_argument, 0, CLI_OPT_FROM}
#define CLI_LONGOPT_TO {"to", required_argument, 0, CLI_OPT_TO}
#define CLI_LONGOPT_OUTPUT {"output", required_argument, 0, 'o'}
#define CLI_LONGOPT_JSON {"json", no_argument, 0, 'j'}
#define CLI_LONGOPT_QUIET {"quiet", no_argument, 0, 'q'}
#define CLI_LONGOPT_OLD_FORMAT {"format", required_argument, 0, 'f'}

/* The --help lines, the same words in every command (and in `geo --help`). */
#define CLI_HELP_FROM "  --from FMT         input format obj|off|ply|stl|drc|gltf|glb; default from the extension\n"
#define CLI_HELP_TO "  --to FMT           output format obj|off|ply|stl|drc|gltf|glb; default from the extension\n"
#define CLI_HELP_OUTPUT "  -o, --output OUT   output mesh ('-' for stdout, with --to)\n"
#define CLI_HELP_JSON "  --json             statistics as JSON on stdout\n"
#define CLI_HELP_QUIET "  -q, --quiet        no summary or warnings on stderr\n"
#define CLI_HELP_OLD_FORMAT_FROM "  --format FMT       the old spelling of --from\n"
#define CLI_HELP_OLD_FORMAT_TO "  --format FMT       the old spelling of --to\n"

/* --memory-limit MB (also spelled --max-memory), the same in every command
 * that makes something whose size the options or the data set: the output
 * and working memory the command may take, estimated before any work and
 * refused at once over it (exit 2 when the options alone pass it, 1 when
 * the data do: README, exit codes). The default is the library's,
 * GEO_MEMORY_LIMIT_DEFAULT (1024 MiB): with several commands at once it
 * leaves room on a machine of a few GiB. A command puts
 * CLI_LONGOPT_MEMORY_LIMIT in its getopt_long table (its value is
 * CLI_OPT_MEMORY_LIMIT), CLI_HELP_MEMORY_LIMIT in its --help, and hands the
 * value to cli_parse_memory_limit(). */
enum { CLI_OPT_MEMORY_LIMIT = 0x1100 };
#define CLI_MEMORY_LIMIT_DEFAULT_MB 1024u
#define CLI_LONGOPT_MEMORY_LIMIT                                                                                      \
    {"memory-limit", required_argument, 0, CLI_OPT_MEMORY_LIMIT}, {"max-memory", required_argument, 0, CLI_OPT_MEMORY_LIMIT}
#define CLI_HELP_MEMORY_LIMIT                                                                                         \
    "  --memory-limit MB  refuse at once work whose output and working memory would pass MB MiB\n"                  \
    "                     (default 1024; also spelled --max-memory)\n"
/* MB (1 .. 2^20) into bytes; a usage error naming the option otherwise. */
bool cli_parse_memory_limit(const char *command, const char *text, uint64_t *bytes);
/* The default in bytes. */
#define CLI_MEMORY_LIMIT_DEFAULT ((uint64_t)CLI_MEMORY_LIMIT_DEFAULT_MB << 20)

/* ---- glTF compression: --draco, --meshopt, --quantize -------------------
 * Every command that writes glTF takes these: CLI_LONGOPT_GLTF in its
 * getopt_long table (cli_io_option takes them), CLI_HELP_GLTF in its
 * --help, cli_gltf_check once the options are parsed (exit 2 for a
 * combination that cannot be: --draco with --meshopt or --quantize, bits out
 * of range, any of them with an output that is not glTF; 4 for a codec this
 * build lacks) and cli_gltf_apply on the geo_write_options it writes with.
 * --meshopt quantizes too, as gltfpack -c does. */
enum { CLI_OPT_DRACO = 0x1200, CLI_OPT_MESHOPT, CLI_OPT_QUANTIZE, CLI_OPT_POSITION_BITS, CLI_OPT_NORMAL_BITS,
       CLI_OPT_UV_BITS };
#define CLI_LONGOPT_GLTF                                                                                              \
    {"draco", no_argument, 0, CLI_OPT_DRACO}, {"meshopt", no_argument, 0, CLI_OPT_MESHOPT},                          \
        {"quantize", no_argument, 0, CLI_OPT_QUANTIZE}, {"position-bits", required_argument, 0, CLI_OPT_POSITION_BITS}, \
        {"normal-bits", required_argument, 0, CLI_OPT_NORMAL_BITS}, {"uv-bits", required_argument, 0, CLI_OPT_UV_BITS}
#define CLI_HELP_GLTF                                                                                                 \
    "  --draco            glTF output: KHR_draco_mesh_compression (bits default 11/8/10)\n"                          \
    "  --meshopt          glTF output: EXT_meshopt_compression, quantized as with --quantize\n"                      \
    "  --quantize         glTF output: KHR_mesh_quantization (bits default 14/8/12)\n"                               \
    "  --position-bits N, --normal-bits N, --uv-bits N\n"                                                             \
    "                     quantisation bits of those (Draco 1..30; otherwise 1..16, normals 2..16)\n"
/* Returns 0, or the exit code after printing why. */
int cli_gltf_check(const char *command, const cli_io *io, const char *output);
struct geo_gltf_write_options;
void cli_gltf_apply(const cli_io *io, struct geo_gltf_write_options *gltf);

/* --threads N, the same in every command with a parallel path: worker
 * threads, 0 = every core; the output has the same bytes for any N. The
 * default comes from GEO_THREADS in the environment (read here, never by the
 * library), else 0. Both are checked at parse time: a value that is not a
 * whole number from 0 to CLI_THREADS_MAX is a usage error (exit 2). */
enum { CLI_OPT_THREADS = 0x1300 };
#define CLI_THREADS_MAX 1024u
#define CLI_LONGOPT_THREADS {"threads", required_argument, 0, CLI_OPT_THREADS}
#define CLI_HELP_THREADS                                                                                              \
    "  --threads N        worker threads, 0 = every core (default $GEO_THREADS, else 0);\n"                        \
    "                     the output is the same for any N\n"
bool cli_parse_threads(const char *command, const char *text, uint32_t *out);
/* *out = GEO_THREADS, or 0 when it is unset or empty; false (a usage error
 * printed) when it is set to something else than a valid --threads value. */
bool cli_threads_default(const char *command, uint32_t *out);

/* Takes one of the shared options (the old --format only where the command
 * had it); false for any other, which the command then handles. */
bool cli_io_option(cli_io *io, int option, const char *arg);

/* A mesh filter (`geo CMD IN [options] -o OUT`): checks for one operand (the
 * input) and -o, then reads the input. Returns an exit code. */
struct geo_mesh;
int cli_mesh_filter_read(const char *command, const cli_io *io, int operand_count, char **operands,
                         struct geo_mesh **in);
/* Writes the filter's result to -o (in --to's format) and destroys it. Returns an exit code. */
int cli_mesh_filter_write(const char *command, const cli_io *io, struct geo_mesh *out);

struct geo_read_stats;
struct geo_write_options;
/* Reads a mesh, printing the reader's warnings on stderr unless quiet.
 * `format` (--from) may be NULL: from the extension. Returns an exit code. */
int cli_read_mesh(const char *command, const char *path, const char *format, bool quiet,
                  struct geo_mesh **out, struct geo_read_stats *stats);
/* The same with the reader's memory limit (0: its default). */
int cli_read_mesh_within(const char *command, const char *path, const char *format, bool quiet,
                         uint64_t memory_limit, struct geo_mesh **out, struct geo_read_stats *stats);
/* Writes a mesh atomically; `format` (--to) may be NULL. Returns an exit code. */
int cli_write_mesh(const char *command, const char *path, const char *format,
                   const struct geo_mesh *mesh, const struct geo_write_options *options);
/* ---- glTF scenes through the mesh commands -------------------------------
 * When both the input and the output are glTF (.gltf / .glb, by --from /
 * --to or the extension), convert, simplify, normals and uv keep the scene:
 * they read it with cli_read_scene, run their mesh operation on every
 * primitive with cli_scene_each_primitive and write it with
 * cli_write_scene, so nodes, transforms, instancing (a mesh several nodes
 * use is processed once), materials, textures, samplers and names stay.
 * Any other output takes the scene flattened, as cli_read_mesh reads it. */
struct geo_scene;
bool cli_scene_route(const char *input, const char *from, const char *output, const char *to);
/* Reads a scene, printing the reader's warnings on stderr unless quiet
 * (but its notes on animations, skins and morph targets, which
 * cli_scene_extras reports more precisely). */
int cli_read_scene(const char *command, const char *path, const char *format, bool quiet, uint64_t memory_limit,
                   struct geo_scene **out);
/* What cli_scene_each_primitive did: every count over the processed
 * primitives (those with faces; line and point primitives are left as they
 * are), before and after. */
typedef struct cli_scene_counts {
    uint32_t meshes, primitives, processed;
    uint64_t triangles_in, triangles_out, vertices_in, vertices_out;
} cli_scene_counts;
/* Calls `fn` on the mesh of each primitive that has faces, once per mesh
 * however many nodes use it; `index` counts the calls from 0. A primitive
 * processed no longer shares its vertices with another (vertex_source).
 * Stops at the first failure, printed naming the primitive. Returns an
 * exit code. */
typedef geo_status (*cli_primitive_fn)(struct geo_mesh *mesh, uint32_t index, void *user);
int cli_scene_each_primitive(const char *command, struct geo_scene *scene, cli_primitive_fn fn, void *user,
                             cli_scene_counts *counts);
/* What the scene does not model (animations, skins, morph targets): read
 * verbatim into *out. Unless `keep` (the geometry stays as it is:
 * convert), what refers to vertices is dropped, named in a warning, and
 * only the animations that move nodes stay (*out NULL when none). A file
 * whose extras cannot be kept as bytes gets a warning saying why, and *out
 * NULL; this never fails the command. */
struct geo_scene_extras;
void cli_scene_extras(const char *command, const char *input, bool keep, bool quiet, struct geo_scene_extras **out);
/* Writes a scene atomically (its images placed as geo_scene_write does,
 * relative to options->source_path), with `extras` (may be NULL) when they
 * still fit it, else naming them in a warning; `format` (--to) may be NULL.
 * Returns an exit code. */
int cli_write_scene(const char *command, const char *path, const char *format, const struct geo_scene *scene,
                    const struct geo_scene_extras *extras, const struct geo_write_options *options);
/* The scene of a glTF to glTF command, read from `input`, written to
 * `output` as cli_write_scene does, with its images placed relative to the
 * input and compressed as io's glTF options say; `options` may be NULL. */
int cli_write_scene_from(const char *command, const char *input, const char *output, const cli_io *io,
                         const struct geo_scene *scene, const struct geo_scene_extras *extras,
                         const struct geo_write_options *options);
/* cli_write_mesh and cli_write_scene with glTF compression (`gltf` from
 * cli_gltf_apply; none: the same as those). */
int cli_write_mesh_gltf(const char *command, const char *path, const char *format, const struct geo_mesh *mesh,
                        const struct geo_write_options *options, const struct geo_gltf_write_options *gltf);
int cli_write_scene_gltf(const char *command, const char *path, const char *format, const struct geo_scene *scene,
                         const struct geo_scene_extras *extras, const struct geo_write_options *options,
                         const struct geo_gltf_write_options *gltf);

/* geo_temp_file_hook for every write: remembers the temporary file so that
 * SIGINT/SIGTERM/SIGHUP remove it before exiting with 128 + signal. */
void cli_track_temp_file(void *user, const char *temp_path);
/* The directory of the running executable (Linux: /proc/self/exe), or false. */
bool cli_executable_dir(char *buf, size_t size);
/* The commands table, for `geo demo`. */
const geo_cli_command *const *cli_commands(size_t *count);

#endif
