/* Texture maps that resolve from a written mesh: see geo_write_options'
 * source_path (geo/io.h) for the policy. */
#ifndef GEO_INTERNAL_TEXTURE_FILES_H
#define GEO_INTERNAL_TEXTURE_FILES_H
#include <stdbool.h>
#include "geo/io.h"
#include "geo/mesh.h"

/* Fills `view` with `mesh` (sharing every array) but materials of its own
 * whose maps name, for out_path, the copies placed beside it, or with
 * `embed` (a .glb) the source image files themselves. Only the maps the
 * format writes are handled: every map for OBJ, the diffuse and bump ones
 * for glTF (`gltf`). Release `view` with geo_textures_release. */
geo_status geo_textures_place(const geo_mesh *mesh, const char *out_path, const geo_write_options *options,
                              bool embed, bool gltf, geo_mesh *view);
void geo_textures_release(const geo_mesh *mesh, geo_mesh *view);

/* The two rules the placement follows, shared with the scene writer
 * (scene_write.c): a URI's %XX escapes decoded in place, and a map's base
 * name made one plain file name ([A-Za-z0-9._-], no leading dot). */
void geo_texture_percent_decode(char *text);
void geo_texture_sanitized_base(const char *map, char *out, size_t size);

#endif
