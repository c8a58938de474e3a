/* Shared pieces of the `geo` subcommands: exit codes, error reporting,
 * argument parsing and a small JSON writer for --json output. */
#ifndef GEO_CLI_H
#define GEO_CLI_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "geo/core.h"

/* Exit codes (ARCHITECTURE.md): */
enum {
    CLI_EXIT_OK = 0,
    CLI_EXIT_DATA = 1,        /* bad input data */
    CLI_EXIT_USAGE = 2,       /* bad command line */
    CLI_EXIT_IO = 3,          /* cannot read or write a file */
    CLI_EXIT_UNSUPPORTED = 4  /* format, feature or backend not available */
};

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
int cli_exit_code(geo_status status);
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

/* The input, output and reporting options every mesh filter (`geo CMD IN [options] -o OUT`) takes:
 * getopt_long values 'f' (--format), 'o' (-o, --output), 'j' (--json) and 'q' (-q, --quiet). */
struct geo_mesh;
typedef struct cli_mesh_filter {
    const char *format, *out_path;
    bool json, quiet;
} cli_mesh_filter;
/* Their getopt_long entries and --help lines, for the filter's own table and usage text. */
#define CLI_MESH_FILTER_LONGOPTS                                                                  \
    {"format", required_argument, 0, 'f'}, {"output", required_argument, 0, 'o'},                 \
        {"json", no_argument, 0, 'j'}, {"quiet", no_argument, 0, 'q'}
#define CLI_MESH_FILTER_HELP                                                                      \
    "  --format FMT       input format (default: from the extension)\n"                            \
    "  -o, --output OUT   output mesh\n"                                                           \
    "  --json             statistics as JSON on stdout\n"                                          \
    "  -q, --quiet        no summary on stderr\n"
/* Takes one of those options; false for any other. */
bool cli_mesh_filter_option(cli_mesh_filter *filter, int option, const char *arg);
/* After the options: checks for one operand (the input) and -o, then reads the input. Returns an exit code. */
int cli_mesh_filter_read(const char *command, const cli_mesh_filter *filter, int operand_count, char **operands,
                         struct geo_mesh **in);
/* Writes the result to -o and destroys it. Returns an exit code. */
int cli_mesh_filter_write(const char *command, const cli_mesh_filter *filter, struct geo_mesh *out);

#endif

struct geo_mesh;
struct geo_read_stats;
struct geo_write_options;
/* Reads a mesh, printing the reader's warnings on stderr unless quiet.
 * `format` may be NULL (from the extension). Returns an exit code. */
int cli_read_mesh(const char *command, const char *path, const char *format, bool quiet,
                  struct geo_mesh **out, struct geo_read_stats *stats);
/* Writes a mesh atomically; `format` may be NULL. Returns an exit code. */
int cli_write_mesh(const char *command, const char *path, const char *format,
                   const struct geo_mesh *mesh, const struct geo_write_options *options);
/* geo_temp_file_hook for every write: remembers the temporary file so that
 * SIGINT/SIGTERM/SIGHUP remove it before exiting with 128 + signal. */
void cli_track_temp_file(void *user, const char *temp_path);
/* The commands table, for `geo demo`. */
const geo_cli_command *const *cli_commands(size_t *count);
