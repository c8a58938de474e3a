/* libFuzzer target: every uv map (planar, cylindrical, spherical, box, LSCM)
 * with fuzzed axis, centre and repeat, and CGAL's LSCM directly. The body and
 * its invariants are in algo_harness.h, which the regression replay
 * (tests/test_fuzz_regressions.c) runs on tests/fuzz/regressions/NAME.uv. */
#include <stddef.h>
#include <stdint.h>

#include "algo_harness.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_target_uv(data, size);
    return 0;
}
