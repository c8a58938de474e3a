/* Measuring helpers for the benchmarks: peak RSS, medians, and the table
 * printer. Times come from the library's own clocks, geo_cpu_seconds (user +
 * sys of the process) and geo_wall_seconds, which its stats report too. */
#ifndef GEO_BENCHUTIL_H
#define GEO_BENCHUTIL_H

#include <stddef.h>

#include "geo/core.h"

double bench_peak_rss_mb(void);   /* ru_maxrss of this process */
double bench_median(double *values, size_t count); /* sorts values */
/* Directory for generated inputs ($GEO_BENCH_CACHE or ./bench-cache), created on demand. */
const char *bench_cache_dir(void);

#endif
