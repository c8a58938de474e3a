/* Recording failures: every fallible function returns through geo_fail(). */
#ifndef GEO_INTERNAL_ERROR_H
#define GEO_INTERNAL_ERROR_H

#include "geo/core.h"

#if defined(__GNUC__)
#define GEO_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define GEO_PRINTF(f, a)
#endif

/* Formats the calling thread's error message and returns `status`, so
 * callers write `return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: ...", ...)`. */
geo_status geo_fail(geo_status status, const char *format, ...) GEO_PRINTF(2, 3);

/* geo_fail(GEO_ERR_OUT_OF_MEMORY, ...) with a standard message. */
geo_status geo_fail_oom(void);

#endif
