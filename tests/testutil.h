/* Helpers shared by the unit tests: data locations and temp paths. */
#ifndef GEO_TESTUTIL_H
#define GEO_TESTUTIL_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "geo/mesh.h"

/* Path of a file under ../shared/data, or NULL (after printing why) when that
 * folder or file is missing, so the caller can skip(). */
const char *test_shared_data(const char *relative, char *buf, size_t size);
/* A fresh path under the build's test temp dir ("<tmp>/<name>"). */
const char *test_tmp_path(const char *name, char *buf, size_t size);
/* A closed, watertight unit sphere (geo's built-in shape, positions only):
 * `slices` around, `stacks` pole to pole. */
geo_mesh *test_make_sphere(int stacks, int slices);
/* An allocator that checks core.h's promise: every free and realloc names
 * the size its block was allocated with (a mismatch is printed and counted),
 * and live_bytes / blocks return to 0 once everything is freed. */
typedef struct test_tracking {
    long long live_bytes, blocks, allocations, mismatches;
} test_tracking;
/* Zeroes *t and returns an allocator that reports into it. */
geo_allocator test_tracking_allocator(test_tracking *t);

/* Asserts the call returned GEO_OK, printing geo_last_error() otherwise. */
#define assert_geo_ok(call)                                                         \
    do {                                                                            \
        geo_status st_ = (call);                                                    \
        if (st_ != GEO_OK)                                                          \
            fail_msg("%s failed: %s (%s)", #call, geo_last_error(), geo_status_name(st_)); \
    } while (0)

#endif
