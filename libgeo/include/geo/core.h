/* libgeo core: version, status codes, the per-thread error message and
 * allocator hooks. Every module header includes this one; <geo/geo.h> is the
 * umbrella that includes them all.
 */
#ifndef GEO_CORE_H
#define GEO_CORE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GEO_VERSION_MAJOR 0
#define GEO_VERSION_MINOR 1
#define GEO_VERSION_PATCH 0
#define GEO_VERSION_STRING "0.1.0"

/* Status of every fallible call. GEO_OK is 0 so `if (status)` means failure. */
typedef enum geo_status {
    GEO_OK = 0,
    GEO_ERR_INVALID_ARGUMENT, /* a parameter out of its documented range */
    GEO_ERR_INVALID_DATA,     /* malformed or inconsistent input data (parse errors, NaN, bad indices) */
    GEO_ERR_IO,               /* open/read/write/rename failed */
    GEO_ERR_OUT_OF_MEMORY,    /* allocation failed */
    GEO_ERR_LIMIT,            /* input would exceed a size or memory limit */
    GEO_ERR_UNSUPPORTED       /* format, feature or backend not available in this build */
} geo_status;

/* Message describing the last failure on the calling thread, e.g.
 * "bunny.obj:1234: face index 90210 out of range (35947 vertices)".
 * Valid until the next failing libgeo call on the same thread; never NULL. */
const char *geo_last_error(void);

#if defined(__GNUC__)
#define GEO_PRINTF(f, a) __attribute__((format(printf, f, a)))
#else
#define GEO_PRINTF(f, a)
#endif

/* Records the calling thread's message (printf-style) and returns `status`,
 * so code built on libgeo (geo-view's renderer, an embedding application)
 * reports through geo_last_error() as libgeo does:
 * `return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: ...", ...)`. */
geo_status geo_fail(geo_status status, const char *format, ...) GEO_PRINTF(2, 3);

/* geo_fail(GEO_ERR_OUT_OF_MEMORY, ...) with a standard message. */
geo_status geo_fail_oom(void);

/* The memory limit of every generator whose options say 0 (tessellation, PN
 * triangles, subdivision, terrain, images, fractals): 1 GiB, the `geo`
 * tool's --memory-limit default. Each estimates the bytes of its output and
 * working memory before it allocates, and refuses a request over its limit
 * with GEO_ERR_LIMIT. */
#define GEO_MEMORY_LIMIT_DEFAULT (1ull << 30)

/* When `bytes` exceed `limit` (0: GEO_MEMORY_LIMIT_DEFAULT), records
 * "<what> (~12.3 GiB), over the memory limit of 1024 MiB", `what` given
 * printf-style ("level 2000 on 32 patches would make 256,064,000
 * triangles"), and returns GEO_ERR_LIMIT; GEO_OK otherwise. */
geo_status geo_check_memory(uint64_t bytes, uint64_t limit, const char *format, ...) GEO_PRINTF(3, 4);

/* Figures for such messages: "256,064,000" and "12.3 GiB" ("more than
 * 1.8e19" and "more than 16 EiB" for UINT64_MAX, a saturated estimate),
 * into `buf` (32 bytes are enough), which is returned. */
const char *geo_count_text(uint64_t count, char *buf, size_t size);
const char *geo_bytes_text(uint64_t bytes, char *buf, size_t size);

/* Name tables of enums whose values count from 0 (names[value]), behind every
 * geo_X_name / geo_X_from_name pair, for code built on libgeo too.
 * geo_enum_name gives names[value], or "unknown" outside the table.
 * geo_enum_from_name stores the value called `name` in *value (left alone
 * otherwise) or returns GEO_ERR_INVALID_ARGUMENT with a message listing the
 * valid names: "unknown strategy 'x' (expected balanced, first or random)". */
#define GEO_COUNT_OF(array) (sizeof(array) / sizeof((array)[0]))
const char *geo_enum_name(const char *const *names, size_t count, int value);
geo_status geo_enum_from_name(const char *const *names, size_t count, const char *what, const char *name,
                              int *value);

/* Short stable identifier of a status ("ok", "invalid-data", ...). */
const char *geo_status_name(geo_status status);

const char *geo_version_string(void);

/* Allocator hooks for embedding applications. Objects created with an
 * allocator keep a pointer to it and use it for every later (re)allocation,
 * so it must outlive them. NULL everywhere means the C library allocator. */
typedef struct geo_allocator {
    void *(*allocate)(void *user, size_t size);
    void *(*reallocate)(void *user, void *ptr, size_t old_size, size_t new_size);
    void (*deallocate)(void *user, void *ptr, size_t size);
    void *user;
} geo_allocator;

/* A borrowed, strided view of vertex data (as meshoptimizer's meshopt_Stream):
 * element i starts at (const char *)data + i * stride. Lets an embedding
 * application pass interleaved vertices without copying. */
typedef struct geo_stream {
    const void *data;
    size_t stride; /* bytes between consecutive elements */
} geo_stream;

/* The clocks behind the `seconds` fields of the stats structs, for callers
 * that time their own steps on the same footing: CPU time of the whole
 * process (every thread), and a monotonic wall clock. Seconds from an
 * arbitrary origin; only differences mean anything. */
double geo_cpu_seconds(void);
double geo_wall_seconds(void);

#ifdef __cplusplus
}
#endif

#endif /* GEO_CORE_H */
