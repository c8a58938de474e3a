/* libFuzzer target: the ply reader on arbitrary bytes must fail cleanly or
 * give a mesh that passes geo_mesh_check. */
#include <stdint.h>
#include <stdlib.h>

#include "geo/io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    geo_read_options options = geo_read_options_default();
    options.format = GEO_FORMAT_PLY;
    options.skip_materials = 1;
    options.memory_limit = 256u << 20; /* declared counts above this fail before allocating */
    geo_mesh *mesh;
    if (geo_mesh_read_memory(data, size, "fuzz.ply", &options, &mesh, NULL) == GEO_OK) {
        if (geo_mesh_check(mesh) != GEO_OK)
            abort();
        geo_mesh_destroy(mesh);
    }
    return 0;
}
