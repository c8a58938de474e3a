/* libFuzzer target: the gltf reader on arbitrary bytes must fail cleanly or
 * give a scene whose flattened mesh passes geo_mesh_check. External buffers
 * resolve against the working directory (the name has no directory). */
#include <stdint.h>
#include <stdlib.h>

#include "geo/io.h"
#include "geo/scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    geo_read_options options = geo_read_options_default();
    options.format = GEO_FORMAT_GLTF;
    options.memory_limit = 256u << 20; /* declared counts above this fail before allocating */
    geo_scene *scene;
    if (geo_scene_read_memory(data, size, "fuzz.gltf", &options, &scene, NULL) == GEO_OK) {
        geo_mesh *mesh;
        if (geo_scene_flatten(scene, GEO_SCENE_NONE, &mesh) == GEO_OK) {
            if (geo_mesh_check(mesh) != GEO_OK)
                abort();
            geo_mesh_destroy(mesh);
        }
        for (uint32_t m = 0; m < scene->mesh_count; m++)
            for (uint32_t p = 0; p < scene->meshes[m].primitive_count; p++)
                if (geo_mesh_check(scene->meshes[m].primitives[p].mesh) != GEO_OK)
                    abort();
        geo_scene_destroy(scene);
    }
    return 0;
}
