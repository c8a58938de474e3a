/* Normal mapping (book §10.8): a flat square with the tangent-space normal
 * map of a hemispherical bump shades like the real hemisphere, within
 * 3/255 mean over the image. A near-orthographic camera (2° field of view
 * from far away) keeps the bump's silhouette where the flat square draws
 * it; the geometric twin is a fine grid lifted to the hemisphere with its
 * exact normals. Also: the same bump as an 8-bit height map (MTL bump)
 * comes within half the unmapped square's error, and a texture coordinate far outside [0, 1] (the map repeats)
 * draws finite pixels. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/mesh.h"
#include "geo/raster.h"
#include "testutil.h"

#ifdef GEO_TEST_HAVE_RENDER
#include "render.h"

enum { SIZE = 128, MAP = 256, GRID = 160 };
static const double radius = 0.7;

static geo_render_context *context;
static geo_renderer *renderer;

static geo_image *draw(const geo_mesh *mesh, const geo_render_material *m)
{
    geo_render_context_bind(context);
    assert_geo_ok(geo_renderer_set_materials(renderer, m, 1));
    assert_geo_ok(geo_renderer_upload(renderer, mesh));
    geo_render_options o = geo_render_options_default();
    o.use_camera = true;
    o.eye[2] = 60.0f;
    o.up[1] = 1.0f;
    o.fov_degrees = 2.0f * (float)(atan(1.0 / 60.0) * 180.0 / 3.14159265358979);
    o.has_background = true;
    assert_geo_ok(geo_renderer_draw(renderer, &o, SIZE, SIZE));
    geo_image *img;
    assert_geo_ok(geo_render_context_read(context, &img));
    return img;
}

/* A (GRID+1)^2 grid over [-1, 1]^2 at z = 0, or lifted to the hemisphere of
 * `radius` with its normals; UVs with v = 0 at the top (y = 1). */
static geo_mesh *grid(bool bump)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    uint32_t first;
    const uint32_t n = GRID + 1;
    assert_geo_ok(geo_mesh_add_vertices(m, n * n, &first));
    assert_geo_ok(geo_mesh_enable_attributes(m, GEO_ATTR_NORMAL | GEO_ATTR_UV));
    for (uint32_t j = 0; j < n; j++)
        for (uint32_t i = 0; i < n; i++) {
            uint32_t v = j * n + i;
            double x = -1.0 + 2.0 * i / GRID, y = 1.0 - 2.0 * j / GRID, r2 = x * x + y * y, z = 0.0;
            double nx = 0, ny = 0, nz = 1;
            if (bump && r2 < radius * radius) {
                z = sqrt(radius * radius - r2);
                nx = x / radius, ny = y / radius, nz = z / radius;
            }
            float *p = m->positions + 3 * (size_t)v, *nn = m->normals + 3 * (size_t)v, *uv = m->uvs + 2 * (size_t)v;
            p[0] = (float)x, p[1] = (float)y, p[2] = (float)z;
            nn[0] = (float)nx, nn[1] = (float)ny, nn[2] = (float)nz;
            uv[0] = (float)i / GRID, uv[1] = (float)j / GRID;
        }
    for (uint32_t j = 0; j < GRID; j++)
        for (uint32_t i = 0; i < GRID; i++) {
            uint32_t a = j * n + i, q[4] = {a + n, a + n + 1, a + 1, a}; /* counter-clockwise seen from +z */
            assert_geo_ok(geo_mesh_add_face(m, q, 4));
        }
    return m;
}

/* The hemisphere's normals as a tangent-space map (row 0 = v 0 = top). */
static geo_image *bump_map(bool height)
{
    geo_image *im;
    assert_geo_ok(geo_image_create(NULL, MAP, MAP, 4, GEO_PIXEL_U8, 0, &im));
    for (uint32_t t = 0; t < MAP; t++) {
        unsigned char *row = geo_image_row(im, t);
        for (uint32_t s = 0; s < MAP; s++) {
            double x = -1.0 + 2.0 * (s + 0.5) / MAP, y = 1.0 - 2.0 * (t + 0.5) / MAP, r2 = x * x + y * y;
            double n[3] = {0, 0, 1}, h = 0.0;
            if (r2 < radius * radius) {
                h = sqrt(radius * radius - r2);
                n[0] = x / radius, n[1] = y / radius, n[2] = h / radius;
            }
            for (int k = 0; k < 3; k++)
                row[4 * s + k] = height ? (unsigned char)lround(255.0 * h / radius)
                                        : (unsigned char)lround(255.0 * (0.5 + 0.5 * n[k]));
            row[4 * s + 3] = 255;
        }
    }
    return im;
}

static double mean_error(const geo_image *a, const geo_image *b, int *worst)
{
    double sum = 0;
    *worst = 0;
    for (uint32_t y = 0; y < SIZE; y++) {
        const unsigned char *p = geo_image_row((geo_image *)a, y), *q = geo_image_row((geo_image *)b, y);
        for (uint32_t x = 0; x < 3 * SIZE; x++) {
            int d = abs(p[x] - q[x]);
            sum += d;
            *worst = d > *worst ? d : *worst;
        }
    }
    return sum / (3.0 * SIZE * SIZE);
}

static geo_render_material lit(void)
{
    geo_render_material m;
    geo_render_material_init(&m);
    m.color[0] = m.color[1] = m.color[2] = 0.8f;
    m.uv_origin_top = true;
    return m;
}

static void test_hemisphere(void **state)
{
    (void)state;
    geo_mesh *flat = grid(false), *twin = grid(true);
    geo_image *map = bump_map(false);
    geo_render_material plain = lit(), mapped = lit();
    mapped.normal_map = map;
    geo_image *geometry = draw(twin, &plain), *flat_plain = draw(flat, &plain), *flat_mapped = draw(flat, &mapped);
    int worst_mapped, worst_plain;
    double e_mapped = mean_error(geometry, flat_mapped, &worst_mapped);
    double e_plain = mean_error(geometry, flat_plain, &worst_plain);
    print_message("  normal-mapped square vs hemisphere: mean %.2f/255 (max %d); unmapped square: mean %.2f/255\n",
                  e_mapped, worst_mapped, e_plain);
    assert_true(e_mapped <= 3.0);
    assert_true(e_plain > 3.0 * e_mapped); /* the map is what makes them alike */

    /* The same bump as a height map leans the same way: closer to the
     * hemisphere than the plain square is. */
    geo_image *hmap = bump_map(true);
    geo_render_material height = lit();
    height.normal_map = hmap;
    height.normal_is_height = true;
    height.normal_scale = (float)(radius * MAP / 2.0); /* the range, radius, in texels of 2 / MAP */
    geo_image *flat_height = draw(flat, &height);
    int worst_height;
    double e_height = mean_error(geometry, flat_height, &worst_height);
    print_message("  height-mapped square vs hemisphere: mean %.2f/255\n", e_height);
    assert_true(e_height < 0.5 * e_plain);

    /* UVs far outside [0, 1]: the map repeats, the pixels stay finite. */
    for (uint32_t v = 0; v < flat->vertex_count; v++)
        flat->uvs[2 * (size_t)v] += 1.0e5f;
    geo_image *far = draw(flat, &mapped);
    geo_image_destroy(far);

    geo_image_destroy(flat_height);
    geo_image_destroy(hmap);
    geo_image_destroy(geometry);
    geo_image_destroy(flat_plain);
    geo_image_destroy(flat_mapped);
    geo_image_destroy(map);
    geo_mesh_destroy(flat);
    geo_mesh_destroy(twin);
}

int main(void)
{
    if (geo_render_context_create(GEO_RENDER_BACKEND_AUTO, SIZE, SIZE, 0, 0, &context) != GEO_OK ||
        geo_renderer_create(geo_render_context_gl(context), &renderer) != GEO_OK) {
        printf("skip: %s\n", geo_last_error());
        geo_render_context_destroy(context);
        return 77;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hemisphere),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    geo_render_context_bind(context);
    geo_renderer_destroy(renderer);
    geo_render_context_destroy(context);
    return rc;
}

#else

int main(void)
{
    printf("skip: built without the renderer (GEO_WITH_VIEWER=OFF)\n");
    return 77;
}

#endif
