/* The body of the glTF and GLB fuzz targets: the scene reader on arbitrary
 * bytes must fail cleanly or give a scene whose every primitive, and whose
 * flattened mesh, pass geo_mesh_check, and whose extras (animations,
 * skins, morph targets) read cleanly and fit it. External buffers resolve against the
 * working directory (the name has no directory). */
#ifndef GEO_FUZZ_SCENE_HARNESS_H
#define GEO_FUZZ_SCENE_HARNESS_H

#include <stdint.h>
#include <stdlib.h>

#include "geo/io.h"
#include "geo/scene.h"

static int fuzz_scene(const uint8_t *data, size_t size, geo_format format, const char *name)
{
    geo_read_options options = geo_read_options_default();
    options.format = format;
    options.memory_limit = 256u << 20; /* declared counts above this fail before allocating */
    geo_scene *scene;
    if (geo_scene_read_memory(data, size, name, &options, &scene, NULL) == GEO_OK) {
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
        /* what the scene does not model, as geo convert reads it: a clean
         * failure, or extras that once they refer to no vertex (what
         * simplify keeps) fit the scene they came with */
        geo_scene_extras *extras;
        if (geo_scene_extras_read_memory(data, size, name, &options, &extras) == GEO_OK && extras) {
            (void)geo_scene_extras_fit(extras, scene);
            char dropped[256];
            geo_scene_extras_drop_geometry(extras, dropped, sizeof dropped);
            if (!geo_scene_extras_fit(extras, scene))
                abort();
            geo_scene_extras_destroy(extras);
        }
        geo_scene_destroy(scene);
    }
    return 0;
}

#endif
