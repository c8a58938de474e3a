/* Measuring helpers for the benchmarks: CPU time (user+sys) of the calling
 * process, wall time, peak RSS, medians, and the table printer. */
#ifndef GEO_BENCHUTIL_H
#define GEO_BENCHUTIL_H

#include <stddef.h>

double bench_cpu_seconds(void);   /* user + sys of this process so far */
double bench_wall_seconds(void);  /* monotonic clock */
double bench_peak_rss_mb(void);   /* ru_maxrss of this process */
double bench_median(double *values, size_t count); /* sorts values */
/* Directory for generated inputs ($GEO_BENCH_CACHE or ./bench-cache), created on demand. */
const char *bench_cache_dir(void);

#endif
