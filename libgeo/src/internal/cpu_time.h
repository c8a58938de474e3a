/* CPU time of the process, for the `seconds` field of a module's stats.
 * The including file defines _POSIX_C_SOURCE before any system header. */
#ifndef GEO_INTERNAL_CPU_TIME_H
#define GEO_INTERNAL_CPU_TIME_H

#include <time.h>

static inline double geo_cpu_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

#endif
