/* The per-thread error message behind geo_last_error(). Thread-local storage
 * is the one piece of state libgeo keeps: it makes the functions reentrant
 * while letting them return plain status codes. */
#include <stdarg.h>
#include <stdio.h>

#include "geo/core.h"
#include "internal/error.h"

static _Thread_local char last_error[1024];

const char *geo_last_error(void)
{
    return last_error;
}

geo_status geo_fail(geo_status status, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vsnprintf(last_error, sizeof last_error, format, args);
    va_end(args);
    return status;
}

geo_status geo_fail_oom(void)
{
    return geo_fail(GEO_ERR_OUT_OF_MEMORY, "out of memory");
}

const char *geo_status_name(geo_status status)
{
    switch (status) {
    case GEO_OK: return "ok";
    case GEO_ERR_INVALID_ARGUMENT: return "invalid-argument";
    case GEO_ERR_INVALID_DATA: return "invalid-data";
    case GEO_ERR_IO: return "io";
    case GEO_ERR_OUT_OF_MEMORY: return "out-of-memory";
    case GEO_ERR_LIMIT: return "limit";
    case GEO_ERR_UNSUPPORTED: return "unsupported";
    }
    return "unknown";
}

const char *geo_version_string(void)
{
    return GEO_VERSION_STRING;
}
