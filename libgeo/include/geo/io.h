/* Mesh file I/O: Wavefront OBJ (+ MTL), OFF, PLY and STL (book §8.2); Draco
 * .drc and glTF 2.0 .gltf / .glb (read as their scene flattened, see
 * geo/scene.h; written as a one-node scene with a primitive per material
 * through the scene writer, geo_scene_write, a .gltf with its <stem>.bin
 * beside it) when built with those backends. Scenes keep their nodes,
 * instancing and materials through geo_scene_read / geo_scene_write.
 *
 * Readers never trust the file: every index, count and number is checked and
 * a failure is reported as "path:line: message" through geo_last_error().
 * Writers write a temporary file beside the target and rename it on success,
 * so a failed write never leaves a partial file. The path "-" means standard
 * input / output (the format must then be given in the options).
 */
#ifndef GEO_IO_H
#define GEO_IO_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum geo_format {
    GEO_FORMAT_AUTO = 0, /* from the file extension */
    GEO_FORMAT_OBJ,
    GEO_FORMAT_OFF,
    GEO_FORMAT_PLY,
    GEO_FORMAT_STL,
    GEO_FORMAT_DRC, /* Draco, when built with GEO_WITH_DRACO */
    GEO_FORMAT_GLTF, /* glTF 2.0 JSON (+ .bin), when built with GEO_WITH_GLTF */
    GEO_FORMAT_GLB   /* glTF 2.0 binary, when built with GEO_WITH_GLTF */
} geo_format;

/* Format from a path's extension (case-insensitive); GEO_FORMAT_AUTO when unknown. */
geo_format geo_format_from_path(const char *path);
/* Format from a name such as "obj" or "ply" (case-insensitive, as
 * extensions are); GEO_ERR_INVALID_ARGUMENT for any other name (*out
 * unchanged; the message lists the valid names). */
geo_status geo_format_from_name(const char *name, geo_format *out);
const char *geo_format_name(geo_format format);

typedef struct geo_read_options {
    geo_format format;           /* 0: from the extension */
    const geo_allocator *allocator;
    bool skip_materials;         /* OBJ: do not open the mtllib file */
    uint64_t memory_limit;       /* bytes a reader may allocate for declared counts; 0: default 16 GiB */
} geo_read_options;
geo_read_options geo_read_options_default(void);

#define GEO_MAX_WARNINGS 8
typedef struct geo_read_stats {
    geo_format format;
    uint64_t bytes;
    uint64_t lines;              /* text formats: lines read */
    /* OBJ element counts as found in the file, before welding */
    uint64_t positions, texcoords, normals;
    uint64_t faces, lines_elements, points;
    uint32_t welded_vertices;    /* unique vertices after welding v/vt/vn triples */
    uint32_t warning_count;      /* total warnings; the first GEO_MAX_WARNINGS are kept */
    char warnings[GEO_MAX_WARNINGS][256];
} geo_read_stats;

/* Reads a mesh from a file (or "-" for stdin). `options` and `stats` may be NULL. */
geo_status geo_mesh_read(const char *path, const geo_read_options *options, geo_mesh **out,
                         geo_read_stats *stats);
/* Reads from memory; `name` is used in messages ("name:line: ...") and, for
 * OBJ, as the base for locating the mtllib (NULL or "-": no materials). */
geo_status geo_mesh_read_memory(const void *data, size_t size, const char *name,
                                const geo_read_options *options, geo_mesh **out,
                                geo_read_stats *stats);

/* Told the name of a write's temporary file while it has one (NULL once it
 * is renamed over the target or removed), so that a program's signal handler
 * can remove it. Called on the writing thread. */
typedef void (*geo_temp_file_hook)(void *user, const char *temp_path);

/* Told each warning of a write (a side file such as an OBJ's .mtl replacing
 * an existing file), as "path: message"; the library never prints. */
typedef void (*geo_write_warning_hook)(void *user, const char *message);

typedef struct geo_write_options {
    geo_format format;           /* 0: from the extension */
    bool binary;                 /* PLY, STL: binary instead of ASCII */
    bool big_endian;             /* binary PLY: big instead of little endian */
    bool no_normals, no_uvs, no_colors; /* omit attributes the mesh has */
    bool no_materials;           /* OBJ: write no .mtl file nor usemtl */
    geo_temp_file_hook temp_file_hook; /* may be NULL */
    void *temp_file_user;
    geo_write_warning_hook warning_hook; /* may be NULL: warnings are dropped */
    void *warning_user;
    /* The file the mesh was read from, or NULL. When set and the output is a
     * file, each texture map (OBJ/MTL; glTF's base colour texture) is looked
     * up against this file's directory (backslashes read as separators) and
     * the output refers to a copy beside it (a sanitized base name; an
     * existing different file there is never replaced: a warning names it
     * and the copy takes a numbered name), or, in a .glb, to the image's
     * bytes embedded verbatim. A map not found is a warning naming it, not
     * a failure (kept as written in an MTL; left out of glTF). NULL: maps are
     * written as they are. */
    const char *source_path;
} geo_write_options;
geo_write_options geo_write_options_default(void);

/* Writes a mesh atomically (or to stdout for "-"). OBJ with materials also
 * writes `<basename>.mtl` beside it; replacing an existing file there is
 * reported through options->warning_hook. An existing device, FIFO or socket
 * is written through (and gets no .mtl); a symbolic link is followed. */
geo_status geo_mesh_write(const char *path, const geo_mesh *mesh, const geo_write_options *options);

/* The file a texture map names, as geo_mesh_write finds it (source_path
 * above) and a renderer should: '\\' read as '/', a glTF URI's (`uri`) %XX
 * escapes decoded, a leading "./" dropped, and a relative name taken beside
 * model_path (NULL or "-": the working directory). Into out (size bytes). */
void geo_texture_file(const char *model_path, const char *map, bool uri, char *out, size_t size);

/* Parses an MTL file's text, appending its materials to `mesh`. */
geo_status geo_mtl_read_memory(const void *data, size_t size, const char *name, geo_mesh *mesh,
                               geo_read_stats *stats);

#ifdef __cplusplus
}
#endif

#endif /* GEO_IO_H */
