/* libFuzzer target: vertex normals (every weight, creases), PN triangles,
 * subdivision (both schemes, builtin and OpenSubdiv, limit or not) of one
 * mesh; or a tessellated set of Bézier patches. The body and its invariants
 * are in algo_harness.h, which the regression replay
 * (tests/test_fuzz_regressions.c) runs on tests/fuzz/regressions/NAME.surface. */
#include <stddef.h>
#include <stdint.h>

#include "algo_harness.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_target_surface(data, size);
    return 0;
}
