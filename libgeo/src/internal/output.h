/* Atomic file output: data goes to a temporary file in the target's directory
 * which is fsync'ed and renamed over the target only when everything was
 * written, so readers never see a partial file. "-" writes to stdout.
 *
 * On Linux the temporary file is created unnamed (O_TMPFILE) and only gets a
 * name (linkat) just before the rename, so a process killed even by SIGKILL
 * while writing leaves nothing behind. Elsewhere, on file systems without
 * O_TMPFILE, or with GEO_OUTPUT_NAMED_TEMP=1 in the environment (how the
 * tests reach this path), it is a named file from the start.
 *
 * Targets: an existing output that is not a regular file (a character or
 * block device, a FIFO, a socket) is written through directly, with no temp
 * file and no rename, so /dev/null stays a device and a FIFO's reader gets
 * the data; its write errors (ENOSPC on /dev/full) are the commit's. A
 * symbolic link is followed (every link of the chain, a dangling one naming
 * the file to create) and the file it ends in is replaced, the temp file in
 * that file's directory; the link stays. The temp file is created 0600 and
 * given, before it gets its final name, an existing target's mode (and owner,
 * where allowed) or a new file's 0666 & ~umask.
 *
 * Temporary names are DIR/.BASE.geo-tmp-PID-N for the target DIR/BASE (BASE
 * cut to 200 bytes, so the name fits NAME_MAX).
 * Policy: a failed write (any error up to and including the rename) removes
 * its temp file before returning; `hook` is told each name before the file
 * exists and NULL once it is gone, so a signal handler (the CLI's, for
 * SIGINT/SIGTERM/SIGHUP) can remove it too. Only an uncatchable end (SIGKILL,
 * power loss) while a named temp file exists can leave one behind; the next
 * write of the same target (once its data is written and synced, just before
 * its rename) removes such files when they are regular files of the same
 * user, untouched for 15 minutes, and their PID is not a live process. Files
 * of other targets or other users, and temps of live writers, are never
 * touched. */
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
    bool direct;      /* an existing device, FIFO or socket: written through, no temp file */
    geo_temp_file_hook hook;
    void *hook_user;
    const geo_allocator *allocator; /* of the two paths */
    size_t path_length;             /* strlen(final_path) */
} geo_output;

/* Opens the temporary file for `path`; its paths are allocated through
 * `allocator` (the written object's; NULL: the C library). */
geo_status geo_output_open(geo_output *out, const char *path, const geo_allocator *allocator);
/* As geo_output_open, telling `hook` (may be NULL) the temp file's name. */
geo_status geo_output_open_hooked(geo_output *out, const char *path, const geo_allocator *allocator,
                                  geo_temp_file_hook hook, void *user);
/* True when the output is a file of its own name (a temp file to be renamed):
 * false for stdout and for written-through devices, FIFOs and sockets, which
 * get no side files (an OBJ's .mtl). */
bool geo_output_is_file(const geo_output *out);
/* Flushes, syncs, closes and renames; on any failure removes the temp file. */
geo_status geo_output_commit(geo_output *out);
/* Closes and removes the temp file (after an error while writing). */
void geo_output_abort(geo_output *out);

#endif
