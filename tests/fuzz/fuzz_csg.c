/* libFuzzer target: a BSP tree (every strategy, tight limits) ordered both
 * ways, with and without a frustum, and point classification; then CSG of two
 * meshes (often moved closed shapes) with the bsp and cgal backends. The body
 * and its invariants are in algo_harness.h, which the regression replay
 * (tests/test_fuzz_regressions.c) runs on tests/fuzz/regressions/NAME.csg. */
#include <stddef.h>
#include <stdint.h>

#include "algo_harness.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_target_csg(data, size);
    return 0;
}
