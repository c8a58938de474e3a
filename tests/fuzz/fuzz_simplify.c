/* libFuzzer target: every LOD mode (ratio, error bound, triangle count;
 * collapse and halfedge; levels; progressive) with libgeo and the OpenMesh and
 * CGAL peers, each result compared with its input. The body and its invariants
 * are in algo_harness.h, which the regression replay
 * (tests/test_fuzz_regressions.c) runs on
 * tests/fuzz/regressions/NAME.simplify. */
#include <stddef.h>
#include <stdint.h>

#include "algo_harness.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_target_simplify(data, size);
    return 0;
}
