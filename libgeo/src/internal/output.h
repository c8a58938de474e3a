/* Atomic file output: data goes to a temporary file in the target's directory
 * which is fsync'ed and renamed over the target only when everything was
 * written, so readers never see a partial file. "-" writes to stdout. */
#ifndef GEO_INTERNAL_OUTPUT_H
#define GEO_INTERNAL_OUTPUT_H

#include <stdio.h>

#include "geo/core.h"

typedef struct geo_output {
    FILE *file;
    char *temp_path;  /* NULL for stdout */
    char *final_path;
} geo_output;

geo_status geo_output_open(geo_output *out, const char *path);
/* Flushes, syncs, closes and renames; on any failure removes the temp file. */
geo_status geo_output_commit(geo_output *out);
/* Closes and removes the temp file (after an error while writing). */
void geo_output_abort(geo_output *out);

#endif
