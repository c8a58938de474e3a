/* libFuzzer target: the gltf reader (scene_harness.h). */
#include "scene_harness.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    return fuzz_scene(data, size, GEO_FORMAT_GLTF, "fuzz.gltf");
}
