/* Atomic file output: data goes to a temporary file in the target's directory
 * which is fsync'ed and renamed over the target only when everything was
 * written, so readers never see a partial file. "-" writes to stdout.
 *
 * On Linux the temporary file is created unnamed (O_TMPFILE) and only gets a
 * name (linkat) just before the rename, so a process killed even by SIGKILL
 * while writing leaves nothing behind. Elsewhere, or on file systems without
 * O_TMPFILE, it is a named mkstemp file from the start. Either way `hook` is
 * told the name while one exists, so a signal handler can remove it. */
#ifndef GEO_INTERNAL_OUTPUT_H
#define GEO_INTERNAL_OUTPUT_H

#include <stdbool.h>
#include <stdio.h>

#include "geo/core.h"
#include "geo/io.h"

typedef struct geo_output {
    FILE *file;
    char *temp_path;  /* the temporary file's name (not yet linked while `unnamed`); NULL for stdout */
    char *final_path;
    bool unnamed;     /* O_TMPFILE: no directory entry until commit */
    geo_temp_file_hook hook;
    void *hook_user;
} geo_output;

geo_status geo_output_open(geo_output *out, const char *path);
/* As geo_output_open, telling `hook` (may be NULL) the temp file's name. */
geo_status geo_output_open_hooked(geo_output *out, const char *path, geo_temp_file_hook hook, void *user);
/* Flushes, syncs, closes and renames; on any failure removes the temp file. */
geo_status geo_output_commit(geo_output *out);
/* Closes and removes the temp file (after an error while writing). */
void geo_output_abort(geo_output *out);

#endif
