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
/* Length of path's directory part including its '/', 0 for none. */
size_t geo_texture_dir_length(const char *path);
/* Where image `rel` (decoded, '/'-separated) of the file at source_path is:
 * itself when absolute, else beside source_path; into src. Returns rel past
 * its leading "./". */
const char *geo_texture_source_file(const char *source_path, const char *rel, char *src, size_t size);
/* The name a copy of an image gets beside out_path: `name`, else name-1,
 * name-2, ... (before its extension), the first that is free or a regular
 * file that already holds it (`holds`), into candidate (the name) and dest
 * (its path); *exists says which. Taking another name than `name` is a
 * warning naming `what`. */
geo_status geo_texture_free_name(const char *out_path, const char *name, bool (*holds)(const char *dest, const void *user),
                                 const void *user, const char *what, const geo_write_options *o, char *candidate,
                                 size_t candidate_size, char *dest, size_t dest_size, bool *exists);

#endif
