/* Bicubic Bézier patch sets (§8.12): storage and the built-in example. The
 * file formats are in patch_io.c, evaluation in patch_eval.c, tessellation
 * in patch_tessellate.c (with patch_grid.c and patch_edges.c). */
#include <string.h>

#include "geo/patch.h"
#include "internal/alloc.h"
#include "internal/error.h"

geo_status geo_patch_set_create(const geo_allocator *allocator, uint32_t patch_count, geo_patch_set **out)
{
    *out = NULL;
    if (patch_count > (1u << 24))
        return geo_fail(GEO_ERR_LIMIT, "patch set: %u patches (limit 2^24)", patch_count);
    geo_patch_set *s = geo_alloc(allocator, sizeof *s);
    if (!s)
        return geo_fail_oom();
    s->patch_count = patch_count;
    s->allocator = allocator;
    size_t bytes = (size_t)patch_count * 48 * sizeof(double);
    s->control = geo_alloc(allocator, bytes);
    if (!s->control) {
        geo_free(allocator, s, sizeof *s);
        return geo_fail_oom();
    }
    memset(s->control, 0, bytes);
    *out = s;
    return GEO_OK;
}

void geo_patch_set_destroy(geo_patch_set *s)
{
    if (!s)
        return;
    geo_free(s->allocator, s->control, (size_t)s->patch_count * 48 * sizeof(double));
    geo_free(s->allocator, s, sizeof *s);
}
geo_status geo_patch_set_example(const geo_allocator *allocator, geo_patch_set **out)
{
    /* A 7x7 net of heights over [0,3]^2: four patches sharing edges, with the
     * three points around every interior join collinear (C1, §8.12). */
    static const double z[7][7] = {{0, 0.4, 0.8, 0.6, 0.4, 0.2, 0},     {0.3, 0.9, 1.2, 1.0, 0.8, 0.5, 0.2},
                                   {0.5, 1.2, 1.8, 1.5, 1.2, 0.8, 0.4}, {0.4, 1.0, 1.4, 1.1, 0.8, 0.5, 0.3},
                                   {0.3, 0.8, 1.0, 0.7, 0.4, 0.2, 0.2}, {0.1, 0.4, 0.5, 0.3, 0.0, -0.2, 0},
                                   {0, 0.1, 0.2, 0.1, -0.3, -0.5, -0.2}};
    geo_status s = geo_patch_set_create(allocator, 4, out);
    if (s)
        return s;
    for (uint32_t p = 0; p < 4; p++) {
        uint32_t pi = p / 2, pj = p % 2;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double *c = (*out)->control + ((size_t)p * 16 + i * 4 + j) * 3;
                int gi = (int)pi * 3 + i, gj = (int)pj * 3 + j;
                double h = z[gi][gj];
                /* Enforce the C1 condition at the interior joins by averaging. */
                if (gi == 3)
                    h = 0.5 * (z[2][gj] + z[4][gj]);
                if (gj == 3)
                    h = 0.5 * ((gi == 3 ? 0.5 * (z[2][2] + z[4][2]) : z[gi][2]) +
                               (gi == 3 ? 0.5 * (z[2][4] + z[4][4]) : z[gi][4]));
                c[0] = 0.5 * gi;
                c[1] = 0.5 * gj;
                c[2] = h;
            }
    }
    return GEO_OK;
}
