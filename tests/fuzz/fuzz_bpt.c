/* libFuzzer target: the patch reader (.bpt and Newell's indexed teaset
 * format, told apart by content) on arbitrary bytes must fail cleanly or give
 * patches that tessellate, uniformly and adaptively, into meshes passing
 * geo_mesh_check with finite normals. Tessellation is kept small so the
 * fuzzer spends its time on the parser. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "geo/patch.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void tessellate(const geo_patch_set *set, const geo_tessellate_options *options)
{
    geo_mesh *mesh;
    if (geo_patch_set_tessellate(set, options, &mesh, NULL) == GEO_OK) {
        if (geo_mesh_check(mesh) != GEO_OK)
            abort();
        for (size_t i = 0; mesh->normals && i < (size_t)mesh->vertex_count * 3; i++)
            if (!isfinite(mesh->normals[i]))
                abort();
        geo_mesh_destroy(mesh);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    geo_patch_set *set;
    if (geo_patch_set_read_memory(data, size, "fuzz.bpt", NULL, &set) != GEO_OK)
        return 0;
    if (set->patch_count <= 64) {
        geo_tessellate_options o = geo_tessellate_options_default();
        o.level = 3;
        o.uvs = true;
        tessellate(set, &o);
        o.quads = true;
        o.flip = true;
        o.no_weld = true;
        tessellate(set, &o);
        o = geo_tessellate_options_default();
        o.tolerance = 1e-2;
        o.level = 8; /* caps the adaptive step count */
        tessellate(set, &o);
    }
    geo_patch_set_destroy(set);
    return 0;
}
