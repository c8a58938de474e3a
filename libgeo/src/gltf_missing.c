/* Without jansson (GEO_WITH_GLTF off or libjansson-dev missing) the glTF
 * reader is not built: every entry point says so. */
#include <stdio.h>
#include <string.h>

#include "geo/scene.h"
#include "internal/error.h"
#include "internal/gltf_io.h"

static geo_status missing(const char *name)
{
    return geo_fail(GEO_ERR_UNSUPPORTED, "%s: glTF support is not built in (GEO_WITH_GLTF=ON and libjansson-dev)",
                    name ? name : "<memory>");
}

geo_status geo_scene_read(const char *path, const geo_read_options *options, geo_scene **out,
                          geo_read_stats *stats)
{
    (void)options, (void)stats;
    *out = NULL;
    return missing(path);
}

geo_status geo_scene_read_memory(const void *data, size_t size, const char *name, const geo_read_options *options,
                                 geo_scene **out, geo_read_stats *stats)
{
    (void)data, (void)size, (void)options, (void)stats;
    *out = NULL;
    return missing(name);
}

geo_status geo_gltf_read_stream(FILE *in, const char *name, const geo_read_options *options, geo_mesh *mesh,
                                geo_read_stats *stats)
{
    (void)in, (void)options, (void)mesh, (void)stats;
    return missing(name);
}

geo_status geo_gltf_write_scene_stream(FILE *out, const char *path, const struct geo_scene *scene,
                                       const struct geo_scene_extras *extras, const geo_write_options *options,
                                       const struct geo_gltf_write_options *gltf, bool glb)
{
    (void)out, (void)scene, (void)extras, (void)options, (void)gltf, (void)glb;
    return missing(path);
}

geo_status geo_gltf_write_mesh_stream(FILE *out, const char *path, const geo_mesh *mesh,
                                      const geo_write_options *options, const struct geo_gltf_write_options *gltf,
                                      bool glb)
{
    (void)out, (void)mesh, (void)options, (void)gltf, (void)glb;
    return missing(path);
}

geo_gltf_write_options geo_gltf_write_options_default(void)
{
    geo_gltf_write_options o;
    memset(&o, 0, sizeof o);
    return o;
}

geo_status geo_gltf_write_options_check(const geo_gltf_write_options *gltf)
{
    (void)gltf;
    return missing("compressed glTF");
}

geo_status geo_scene_write_gltf(const char *path, const geo_scene *scene, const geo_scene_extras *extras,
                                const geo_write_options *options, const geo_gltf_write_options *gltf)
{
    (void)scene, (void)extras, (void)options, (void)gltf;
    return missing(path);
}

geo_status geo_mesh_write_gltf(const char *path, const geo_mesh *mesh, const geo_write_options *options,
                               const geo_gltf_write_options *gltf)
{
    (void)mesh, (void)options, (void)gltf;
    return missing(path);
}

geo_status geo_gltf_read_image_file(const geo_allocator *a, const char *file, unsigned char **data, size_t *size)
{
    (void)a;
    *data = NULL;
    *size = 0;
    return missing(file);
}

geo_status geo_scene_write(const char *path, const geo_scene *scene, const geo_write_options *options)
{
    (void)scene, (void)options;
    return missing(path);
}

geo_status geo_scene_write_extras(const char *path, const geo_scene *scene, const geo_scene_extras *extras,
                                  const geo_write_options *options)
{
    (void)scene, (void)extras, (void)options;
    return missing(path);
}

geo_status geo_scene_extras_read(const char *path, const geo_read_options *options, geo_scene_extras **out)
{
    (void)options;
    *out = NULL;
    return missing(path);
}

void geo_scene_extras_destroy(geo_scene_extras *extras)
{
    (void)extras;
}

const char *geo_scene_extras_description(const geo_scene_extras *extras)
{
    (void)extras;
    return "";
}

bool geo_scene_extras_fit(const geo_scene_extras *extras, const geo_scene *scene)
{
    (void)scene;
    return !extras;
}

bool geo_scene_extras_drop_geometry(geo_scene_extras *extras, char *dropped, size_t size)
{
    (void)extras;
    if (size)
        dropped[0] = '\0';
    return false;
}

geo_status geo_scene_extras_read_memory(const void *data, size_t size, const char *name,
                                        const geo_read_options *options, geo_scene_extras **out)
{
    (void)data, (void)size, (void)options;
    *out = NULL;
    return missing(name);
}
