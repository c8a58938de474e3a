/* Where `geo demo` finds its inputs, so that the gallery is the same on any
 * machine: the project's own data/ (beside the executable in a build tree,
 * or the installed share/libgeo), then the Debian data packages
 * scripts/setup installs, then ../shared/data (GEO_SHARED_DATA) as a last
 * resort. Every input is read into memory and told apart by where it came
 * from, which the demo's log says. */
#ifndef GEO_CLI_DEMO_INPUTS_H
#define GEO_CLI_DEMO_INPUTS_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

/* One input and the places it may be found; any field but `what` may be NULL. */
typedef struct cli_demo_want {
    const char *what;    /* "Newell's teapot", for the log */
    const char *asset;   /* a file of the project's data/: "teapot.bpt" */
    const char *package; /* a Debian package holding it: "libcgal-demo" */
    const char *archive; /* in it, a .tar.gz holding the file, or NULL when `file` is a plain path */
    const char *archive_env; /* an environment variable that, when set, names the archive's copy to read */
    const char *file;    /* the archive's member, or the package's file */
    const char *shared;  /* a path under ../shared/data: "models/stanford-bunny.obj" */
} cli_demo_want;

typedef struct cli_demo_input {
    char *data; /* the file's bytes, NUL-terminated (not counted in size) */
    size_t size;
    char name[256];   /* the file's own name ("bunny00.off"): readers take the format from it */
    char origin[512]; /* where it came from, for the log: "data/teapot.bpt", "libcgal-demo: bunny00.off" */
} cli_demo_input;

/* Reads the first copy of `want` found. When there is none, says so loudly
 * on stderr and on `log` (naming every place looked in and what `outputs`
 * will lack) and returns false; the caller writes the rest of its examples
 * and reports the gap in its exit code (cli_demo_missing). */
bool cli_demo_input_load(const cli_demo_want *want, const char *outputs, FILE *log, cli_demo_input *in);
void cli_demo_input_free(cli_demo_input *in);

/* The exit code of an example that wrote all it could but lacked an input. */
enum { CLI_DEMO_MISSING_INPUT = 3 }; /* CLI_EXIT_IO: a file that could not be read */

#endif
