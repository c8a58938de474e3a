/* libFuzzer target: 2D polygons with holes through every method (ear, cdt,
 * fan, vector), the area of a simple one checked against its shoelace area; or
 * mesh faces of 3 to 6 corners through every method. The body and its
 * invariants are in algo_harness.h, which the regression replay
 * (tests/test_fuzz_regressions.c) runs on
 * tests/fuzz/regressions/NAME.triangulate. */
#include <stddef.h>
#include <stdint.h>

#include "algo_harness.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_target_triangulate(data, size);
    return 0;
}
