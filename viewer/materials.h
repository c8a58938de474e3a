/* Materials for the renderer from what a file says: OBJ/MTL's Kd, d (or Tr;
 * below 1 it blends) and map_Kd, or a glTF scene's baseColorFactor,
 * baseColorTexture, samplers, alphaMode / alphaCutoff, doubleSided and
 * KHR_materials_unlit (book §7, §10, §12.7). Texture files are found against the model's directory and
 * decoded with geo/image.h. Shared by `geo render` and `geo-view`, which
 * print the warnings (the library never does).
 *
 * A texture that is missing, unreadable or broken is a warning, and its
 * material draws the renderer's magenta fallback checker; only running out
 * of memory fails.
 */
#ifndef GEO_VIEWER_MATERIALS_H
#define GEO_VIEWER_MATERIALS_H

#include <stdint.h>

#include "geo/image.h"
#include "geo/mesh.h"
#include "geo/scene.h"
#include "render.h"

typedef void (*geo_render_warning_fn)(void *user, const char *message);

typedef struct geo_render_material_set {
    uint32_t count; /* the mesh's materials, and one more for `default_texture` */
    geo_render_material *materials;
    uint32_t image_count;
    geo_image **images; /* decoded, shared by the materials that name the same file or image */
    uint32_t textures;  /* materials with a decoded texture */
    uint32_t missing;   /* materials whose texture could not be loaded */
} geo_render_material_set;

/* The materials of `mesh`, read from `source_path` (its directory resolves
 * relative texture paths; NULL or "-": the current directory). With `scene`
 * (the glTF the mesh was flattened from, whose materials are the mesh's in
 * the same order) the glTF materials are used. `default_texture`, when not
 * NULL, is an image for the faces without a material (an OBJ with no MTL,
 * as Spot has). Decoding keeps to memory_limit (0: the default). */
geo_status geo_render_materials_load(const geo_mesh *mesh, const char *source_path, const geo_scene *scene,
                                     const char *default_texture, uint64_t memory_limit, geo_render_warning_fn warn,
                                     void *user, geo_render_material_set *out);
void geo_render_materials_free(geo_render_material_set *set);

/* A linear colour component to sRGB encoding (IEC 61966-2-1). */
float geo_render_srgb_encode(float linear);

#endif
