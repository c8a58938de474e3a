/* libFuzzer target: the MTL parser on arbitrary bytes. */
#include <stdint.h>
#include <stdlib.h>

#include "geo/io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    geo_mesh *mesh;
    if (geo_mesh_create(NULL, &mesh) != GEO_OK)
        return 0;
    (void)geo_mtl_read_memory(data, size, "fuzz.mtl", mesh, NULL);
    geo_mesh_destroy(mesh);
    return 0;
}
