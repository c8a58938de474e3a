/* The two clocks of geo/core.h: one home for every `seconds` the library
 * reports and every timing the tools print. */
#define _POSIX_C_SOURCE 200809L
#include <time.h>

#include "geo/core.h"

static double clock_seconds(clockid_t id)
{
    struct timespec t;
    clock_gettime(id, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

double geo_cpu_seconds(void)
{
    return clock_seconds(CLOCK_PROCESS_CPUTIME_ID);
}

double geo_wall_seconds(void)
{
    return clock_seconds(CLOCK_MONOTONIC);
}
