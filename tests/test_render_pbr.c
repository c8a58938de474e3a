/* Shading models on a unit sphere seen from the front, rendered headless
 * (book §7, §10.10): the book's Blinn-Phong with an MTL's Ks and Ns, and
 * glTF metallic-roughness under the built-in sky (brighter from above than
 * from the ground below; a smooth metal mirrors the sky's horizon, a rough
 * dielectric does not; emissive adds light of its colour; vertex colours
 * tint; non-finite factors draw as the defaults, never as NaN pixels). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/mesh.h"
#include "geo/raster.h"
#include "testutil.h"

#ifdef GEO_TEST_HAVE_RENDER
#include "render.h"

enum { SIZE = 96 };

static geo_render_context *context;
static geo_renderer *renderer;
static geo_mesh *sphere;

static geo_image *draw(const geo_mesh *mesh, const geo_render_material *m)
{
    geo_render_context_bind(context);
    assert_geo_ok(geo_renderer_set_materials(renderer, m, 1));
    assert_geo_ok(geo_renderer_upload(renderer, mesh));
    geo_render_options o = geo_render_options_default();
    o.view = GEO_VIEW_FRONT;
    o.has_background = true; /* black: every lit pixel is the sphere's */
    assert_geo_ok(geo_renderer_draw(renderer, &o, SIZE, SIZE));
    geo_image *img;
    assert_geo_ok(geo_render_context_read(context, &img));
    return img;
}

static const unsigned char *pixel(const geo_image *img, int x, int y)
{
    return (const unsigned char *)geo_image_row((geo_image *)img, (uint32_t)y) + 3 * x;
}

static double luma(const unsigned char *p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

/* Mean and spread of the luminance over the disc (pixels within 0.8 of its radius). */
static void disc_stats(const geo_image *img, double *mean, double *stddev, int *max)
{
    double s = 0, s2 = 0;
    int n = 0;
    *max = 0;
    for (int y = 0; y < SIZE; y++)
        for (int x = 0; x < SIZE; x++) {
            double dx = (x + 0.5) / SIZE * 2 - 1, dy = (y + 0.5) / SIZE * 2 - 1;
            if (dx * dx + dy * dy > 0.8 * 0.8 * 0.9)
                continue;
            double l = luma(pixel(img, x, y));
            s += l, s2 += l * l, n++;
            for (int k = 0; k < 3; k++)
                *max = pixel(img, x, y)[k] > *max ? pixel(img, x, y)[k] : *max;
        }
    *mean = s / n;
    *stddev = sqrt(s2 / n - *mean * *mean);
}

static geo_render_material pbr(float base, float metallic, float roughness)
{
    geo_render_material m;
    geo_render_material_init(&m);
    m.color[0] = m.color[1] = m.color[2] = base;
    m.pbr = true;
    m.metallic = metallic;
    m.roughness = roughness;
    m.occlusion_strength = 1.0f;
    return m;
}

static void test_blinn_phong(void **state)
{
    (void)state;
    geo_render_material m;
    geo_render_material_init(&m);
    m.color[0] = m.color[1] = m.color[2] = 0.5f;
    m.has_specular = true; /* Ks 0: no highlight at all */
    geo_image *dull = draw(sphere, &m);
    m.specular[0] = m.specular[1] = m.specular[2] = 1.0f;
    m.shininess = 200.0f;
    geo_image *shiny = draw(sphere, &m);
    double md, sd, ms, ss;
    int xd, xs;
    disc_stats(dull, &md, &sd, &xd);
    disc_stats(shiny, &ms, &ss, &xs);
    print_message("  Ks 0: max %d; Ks 1, Ns 200: max %d (mean %.1f vs %.1f)\n", xd, xs, md, ms);
    /* Without Ks the brightest is Kd (ambient + diffuse) = 0.5 * (0.2 + 0.8). */
    assert_true(xd <= (int)(0.5 * (0.2 + 0.8) * 255 + 2));
    assert_true(xs >= 250);
    assert_true(fabs(ms - md) < 6.0); /* a small, sharp highlight */
    geo_image_destroy(dull);
    geo_image_destroy(shiny);
}

static void test_metallic_roughness(void **state)
{
    (void)state;
    geo_render_material rough = pbr(0.8f, 0.0f, 1.0f), metal = pbr(0.95f, 1.0f, 0.08f);
    geo_image *a = draw(sphere, &rough), *b = draw(sphere, &metal);
    double ma, sa, mb, sb;
    int xa, xb;
    disc_stats(a, &ma, &sa, &xa);
    disc_stats(b, &mb, &sb, &xb);
    double top = luma(pixel(a, SIZE / 2, SIZE / 2 - SIZE / 4)), bottom = luma(pixel(a, SIZE / 2, SIZE / 2 + SIZE / 4));
    print_message("  rough dielectric: mean %.1f spread %.1f, top %.0f bottom %.0f; smooth metal: mean %.1f spread %.1f\n",
                  ma, sa, top, bottom, mb, sb);
    assert_true(top > bottom + 20.0); /* the sky above, the ground below */
    assert_true(sb > sa + 5.0);       /* the metal mirrors the horizon */
    geo_image_destroy(a);
    geo_image_destroy(b);
}

static void test_emissive_colors_nan(void **state)
{
    (void)state;
    geo_render_material m = pbr(0.0f, 0.0f, 1.0f);
    m.emissive[0] = 1.0f;
    geo_image *img = draw(sphere, &m);
    const unsigned char *c = pixel(img, SIZE / 2, SIZE / 2);
    print_message("  emissive red on black: %d %d %d\n", c[0], c[1], c[2]);
    assert_true(c[0] > 200 && c[0] > c[1] + 120);
    geo_image_destroy(img);
    /* Red vertex colours tint a white material. */
    geo_mesh *tinted;
    assert_geo_ok(geo_mesh_copy(sphere, &tinted));
    assert_geo_ok(geo_mesh_enable_attributes(tinted, GEO_ATTR_COLOR));
    for (uint32_t v = 0; v < tinted->vertex_count; v++) {
        float rgba[4] = {1.0f, 0.1f, 0.1f, 1.0f};
        memcpy(tinted->colors + 4 * (size_t)v, rgba, sizeof rgba);
    }
    m = pbr(1.0f, 0.0f, 1.0f);
    img = draw(tinted, &m);
    c = pixel(img, SIZE / 2, SIZE / 2);
    print_message("  red vertex colours: %d %d %d\n", c[0], c[1], c[2]);
    assert_true(c[0] > 2 * c[1]);
    geo_image_destroy(img);
    geo_mesh_destroy(tinted);
    /* Non-finite factors: drawn as metallic 1, roughness 1, no emission. */
    m = pbr(0.8f, NAN, NAN);
    m.emissive[1] = NAN;
    m.occlusion_strength = INFINITY;
    img = draw(sphere, &m);
    geo_render_material d = pbr(0.8f, 1.0f, 1.0f);
    geo_image *ref = draw(sphere, &d);
    int worst = 0;
    for (int y = 0; y < SIZE; y++)
        for (int x = 0; x < SIZE; x++)
            for (int k = 0; k < 3; k++) {
                int e = abs(pixel(img, x, y)[k] - pixel(ref, x, y)[k]);
                worst = e > worst ? e : worst;
            }
    print_message("  NaN factors against the defaults: worst %d/255\n", worst);
    assert_true(worst == 0);
    geo_image_destroy(img);
    geo_image_destroy(ref);
}

int main(void)
{
    if (geo_render_context_create(GEO_RENDER_BACKEND_AUTO, SIZE, SIZE, 0, 0, &context) != GEO_OK ||
        geo_renderer_create(geo_render_context_gl(context), &renderer) != GEO_OK) {
        printf("skip: %s\n", geo_last_error());
        geo_render_context_destroy(context);
        return 77;
    }
    sphere = test_make_sphere(48, 96);
    assert_geo_ok(geo_mesh_enable_attributes(sphere, GEO_ATTR_NORMAL));
    memcpy(sphere->normals, sphere->positions, 3 * sizeof(float) * sphere->vertex_count);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_blinn_phong),
        cmocka_unit_test(test_metallic_roughness),
        cmocka_unit_test(test_emissive_colors_nan),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    geo_mesh_destroy(sphere);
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
