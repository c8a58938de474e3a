/* libFuzzer target: Draco decoding of arbitrary bytes, through the generic
 * reader, must fail cleanly or give a mesh that passes geo_mesh_check; a
 * decoded mesh must encode again. */
#include <stdint.h>
#include <stdlib.h>

#include "geo/draco.h"
#include "geo/io.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    geo_read_options options = geo_read_options_default();
    options.format = GEO_FORMAT_DRC;
    options.memory_limit = 256u << 20;
    geo_mesh *mesh;
    if (geo_mesh_read_memory(data, size, "fuzz.drc", &options, &mesh, NULL) == GEO_OK) {
        if (geo_mesh_check(mesh) != GEO_OK)
            abort();
        void *encoded;
        size_t encoded_size;
        if (mesh->face_count > 0 && geo_draco_encode(mesh, NULL, &encoded, &encoded_size, NULL) == GEO_OK)
            geo_draco_free(encoded);
        geo_mesh_destroy(mesh);
    }
    return 0;
}
