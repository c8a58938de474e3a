/* KHR_draco_mesh_compression: a primitive whose geometry is a Draco
 * bitstream in a buffer view, decoded through the Draco shim
 * (geo_draco_decode_into; without GEO_WITH_DRACO the extension is not
 * supported and a file that requires it is refused). Attributes are taken by
 * their Draco semantic (position, normal, texture coordinate), which is how
 * encoders write them; the decoded vertex count must be the POSITION
 * accessor's, as the extension requires. */
#include <stdio.h>
#include <string.h>

#include "internal/draco_io.h"
#include "internal/error.h"
#include "internal/gltf.h"

geo_status geo_gltf_read_draco_primitive(geo_gltf_ctx *c, json_t *draco, const char *path, uint64_t vertex_count,
                                         geo_mesh *mesh)
{
    char where[192];
    snprintf(where, sizeof where, "%s.extensions.KHR_draco_mesh_compression", path);
    int32_t view;
    json_t *attributes;
    geo_status s = geo_gltf_get_index(c, draco, "bufferView", where, c->view_count, "buffer view", &view);
    if (!s && view < 0)
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "no bufferView");
    if (!s)
        s = geo_gltf_get_object(c, draco, "attributes", where, &attributes);
    if (!s && (!attributes || !json_object_get(attributes, "POSITION")))
        s = geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "no POSITION attribute");
    if (s)
        return s;
    char name[512];
    snprintf(name, sizeof name, "%s: %s", c->name, where);
    const geo_gltf_bytes *b = &c->views[view].bytes;
    s = geo_draco_decode_into(b->data, (size_t)b->size, name, c->memory_limit, mesh);
    if (s)
        return s;
    if (mesh->vertex_count != vertex_count)
        return geo_gltf_fail(c, GEO_ERR_INVALID_DATA, where, "decodes to %u vertices, the POSITION accessor has %llu",
                             mesh->vertex_count, (unsigned long long)vertex_count);
    return GEO_OK;
}
