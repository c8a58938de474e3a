/* The exit codes of `geo` and `geo-view` (README, ARCHITECTURE.md) and the
 * one table from a geo_status to them. The library reports what went wrong;
 * which number a shell sees is the programs' policy, so it lives here, not in
 * libgeo. Header-only: geo-view includes it without linking the CLI. */
#ifndef GEO_CLI_EXIT_CODES_H
#define GEO_CLI_EXIT_CODES_H

#include "geo/core.h"

enum {
    CLI_EXIT_OK = 0,
    CLI_EXIT_DATA = 1,        /* bad input data */
    CLI_EXIT_USAGE = 2,       /* bad command line */
    CLI_EXIT_IO = 3,          /* cannot read or write a file */
    CLI_EXIT_UNSUPPORTED = 4  /* format, feature or backend not available */
};

/* A bad argument is the caller's mistake, so a usage error; running out of
 * memory or past a limit is blamed on the data that asked for it. */
static inline int cli_exit_code(geo_status status)
{
    switch (status) {
    case GEO_OK: return CLI_EXIT_OK;
    case GEO_ERR_INVALID_ARGUMENT: return CLI_EXIT_USAGE;
    case GEO_ERR_IO: return CLI_EXIT_IO;
    case GEO_ERR_UNSUPPORTED: return CLI_EXIT_UNSUPPORTED;
    case GEO_ERR_INVALID_DATA:
    case GEO_ERR_OUT_OF_MEMORY:
    case GEO_ERR_LIMIT: return CLI_EXIT_DATA;
    }
    return CLI_EXIT_DATA;
}

#endif
