/* Alpha modes and transparency (book §12.7), rendered headless with unlit
 * materials so every pixel has a colour the test can compute itself:
 * OPAQUE ignores alpha, MASK cuts out below alphaCutoff, single-sided faces
 * seen from behind are culled and double-sided ones drawn, and two
 * semi-transparent quads that cross each other match a software composite
 * of the analytic fragments (ray-plane hits blended back to front) within
 * 2/255 per channel, which the per-object sort the BSP order replaces
 * fails. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/mesh.h"
#include "geo/raster.h"
#include "testutil.h"

#ifdef GEO_TEST_HAVE_RENDER
#include "render.h"

enum { SIZE = 128 };
static const float background[3] = {0.1f, 0.6f, 0.2f};
static const float fov_degrees = 35.0f, eye_z = 4.0f;

static geo_render_context *context;
static geo_renderer *renderer;

/* Quads as faces with one material each. */
static geo_mesh *quads(const float (*corners)[4][3], uint32_t count, bool uvs)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (uint32_t q = 0; q < count; q++) {
        uint32_t first;
        assert_geo_ok(geo_mesh_add_vertices(m, 4, &first));
        memcpy(m->positions + 3 * (size_t)first, corners[q], sizeof corners[q]);
        uint32_t c[4] = {first, first + 1, first + 2, first + 3};
        assert_geo_ok(geo_mesh_add_face(m, c, 4));
    }
    if (uvs) {
        assert_geo_ok(geo_mesh_enable_attributes(m, GEO_ATTR_UV));
        static const float uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};
        for (uint32_t q = 0; q < count; q++)
            memcpy(m->uvs + 8 * (size_t)q, uv, sizeof uv);
    }
    assert_geo_ok(geo_mesh_enable_face_materials(m));
    for (uint32_t q = 0; q < count; q++) {
        geo_material mat;
        geo_material_init(&mat);
        uint32_t id;
        assert_geo_ok(geo_mesh_add_material(m, &mat, &id));
        m->face_materials[q] = id;
    }
    return m;
}

static geo_render_material unlit(float r, float g, float b, float a, geo_render_alpha mode)
{
    geo_render_material m;
    geo_render_material_init(&m);
    m.color[0] = r, m.color[1] = g, m.color[2] = b, m.color[3] = a;
    m.alpha_mode = mode;
    m.unlit = true;
    return m;
}

static geo_image *draw(const geo_mesh *mesh, const geo_render_material *materials, uint32_t count, bool per_object)
{
    geo_render_context_bind(context);
    assert_geo_ok(geo_renderer_set_materials(renderer, materials, count));
    assert_geo_ok(geo_renderer_upload(renderer, mesh));
    geo_render_options o = geo_render_options_default();
    o.use_camera = true;
    o.eye[2] = eye_z;
    o.up[1] = 1.0f;
    o.fov_degrees = fov_degrees;
    o.has_background = true;
    memcpy(o.background, background, sizeof o.background);
    o.transparency_per_object = per_object;
    assert_geo_ok(geo_renderer_draw(renderer, &o, SIZE, SIZE));
    geo_image *img;
    assert_geo_ok(geo_render_context_read(context, &img));
    return img;
}

static const unsigned char *pixel(const geo_image *img, int x, int y)
{
    return (const unsigned char *)geo_image_row((geo_image *)img, (uint32_t)y) + 3 * x;
}

static int diff(const unsigned char *p, const float c[3])
{
    int worst = 0;
    for (int k = 0; k < 3; k++) {
        int d = abs((int)p[k] - (int)lroundf(c[k] * 255.0f));
        worst = d > worst ? d : worst;
    }
    return worst;
}

/* The eye ray through image point (x, y) (pixels, top row first). */
static void ray(double x, double y, double dir[3])
{
    double t = tan(0.5 * fov_degrees * 3.14159265358979 / 180.0);
    dir[0] = (2.0 * x / SIZE - 1.0) * t;
    dir[1] = (1.0 - 2.0 * y / SIZE) * t;
    dir[2] = -1.0;
}

/* OPAQUE draws colour alpha 0.3 as opaque; MASK with a texture whose left
 * half has alpha 0 shows the background there; a quad facing away is culled
 * unless double-sided. Four quads side by side, tested at their centres. */
static void test_alpha_modes(void **state)
{
    (void)state;
    const float w = 0.25f;
    float c[4][4][3];
    const float cx[4] = {-0.9f, -0.3f, 0.3f, 0.9f};
    for (int q = 0; q < 4; q++) {
        const float ccw[4][2] = {{-w, -w}, {w, -w}, {w, w}, {-w, w}}, cw[4][2] = {{-w, -w}, {-w, w}, {w, w}, {w, -w}};
        const float (*k)[2] = q >= 2 ? cw : ccw; /* quads 2 and 3 face away from the eye */
        for (int i = 0; i < 4; i++) {
            c[q][i][0] = cx[q] + k[i][0];
            c[q][i][1] = k[i][1];
            c[q][i][2] = 0.0f;
        }
    }
    geo_mesh *mesh = quads((const float(*)[4][3])c, 4, true);
    geo_image *tex;
    assert_geo_ok(geo_image_create(NULL, 4, 4, 4, GEO_PIXEL_U8, 0, &tex));
    for (uint32_t y = 0; y < 4; y++) {
        unsigned char *row = geo_image_row(tex, y);
        for (uint32_t x = 0; x < 4; x++)
            row[4 * x] = row[4 * x + 1] = row[4 * x + 2] = 255, row[4 * x + 3] = x < 2 ? 0 : 255;
    }
    geo_render_material m[4] = {unlit(0.9f, 0.2f, 0.1f, 0.3f, GEO_RENDER_ALPHA_OPAQUE),
                                unlit(0.2f, 0.3f, 0.9f, 1.0f, GEO_RENDER_ALPHA_MASK),
                                unlit(0.9f, 0.9f, 0.1f, 1.0f, GEO_RENDER_ALPHA_OPAQUE),
                                unlit(0.9f, 0.1f, 0.9f, 1.0f, GEO_RENDER_ALPHA_OPAQUE)};
    m[1].texture = tex;
    m[1].min_filter = m[1].mag_filter = 0x2600; /* GL_NEAREST: the cut stays at the texel edge */
    m[3].double_sided = true;
    geo_image *img = draw(mesh, m, 4, false);
    /* Image x of a world point on z = 0 with the camera at eye_z. */
    double t = tan(0.5 * fov_degrees * 3.14159265358979 / 180.0);
#define PX(wx) ((int)(((wx) / (eye_z * t) + 1.0) * 0.5 * SIZE))
    int yc = SIZE / 2;
    print_message("  opaque %d, mask left %d, mask right %d, culled %d, double-sided %d\n",
                  diff(pixel(img, PX(cx[0]), yc), m[0].color), diff(pixel(img, PX(cx[1] - 0.12), yc), background),
                  diff(pixel(img, PX(cx[1] + 0.12), yc), m[1].color), diff(pixel(img, PX(cx[2]), yc), background),
                  diff(pixel(img, PX(cx[3]), yc), m[3].color));
    assert_true(diff(pixel(img, PX(cx[0]), yc), m[0].color) <= 1);
    assert_true(diff(pixel(img, PX(cx[1] - 0.12), yc), background) <= 1);
    assert_true(diff(pixel(img, PX(cx[1] + 0.12), yc), m[1].color) <= 1);
    assert_true(diff(pixel(img, PX(cx[2]), yc), background) <= 1);
    assert_true(diff(pixel(img, PX(cx[3]), yc), m[3].color) <= 1);
#undef PX
    geo_image_destroy(img);
    geo_image_destroy(tex);
    geo_mesh_destroy(mesh);
}

/* Two quads crossing along x = 0: A in z = 0.6 x (red), B in z = -0.6 x
 * (blue), both alpha 0.5. Left of the crossing A is behind B, right of it in
 * front, so no order of the two objects is right everywhere. */
static const float slope = 0.6f;
static const float colors[2][4] = {{0.9f, 0.1f, 0.1f, 0.5f}, {0.1f, 0.2f, 0.9f, 0.5f}};

/* The composite at image point (x, y); *hits receives which quads the ray
 * meets and in which order (bit pattern plus order flag). */
static void composite(double x, double y, float out[3], int *hits)
{
    double d[3];
    ray(x, y, d);
    double s[2];
    bool hit[2];
    for (int q = 0; q < 2; q++) {
        double k = q == 0 ? slope : -slope; /* z = k x: eye_z + s dz = k s dx */
        s[q] = eye_z / (k * d[0] - d[2]);
        double px = s[q] * d[0], py = s[q] * d[1];
        hit[q] = s[q] > 0 && fabs(px) <= 1.0 && fabs(py) <= 1.0;
    }
    memcpy(out, background, sizeof background);
    int first = s[0] > s[1] ? 0 : 1; /* the farther first */
    for (int i = 0; i < 2; i++) {
        int q = i == 0 ? first : 1 - first;
        if (!hit[q])
            continue;
        for (int k = 0; k < 3; k++)
            out[k] = colors[q][3] * colors[q][k] + (1.0f - colors[q][3]) * out[k];
    }
    *hits = (hit[0] ? 1 : 0) | (hit[1] ? 2 : 0) | (first ? 4 : 0);
}

/* Pixels compared and the worst and the count over 2/255; pixels whose
 * neighbourhood (±0.75 px) changes which quads are hit or their order are
 * edges, where coverage is partial, and are left out. */
static void compare(const geo_image *img, int *compared, int *worst, int *over)
{
    *compared = *worst = *over = 0;
    for (int y = 0; y < SIZE; y++)
        for (int x = 0; x < SIZE; x++) {
            float c[3];
            int h, hn;
            composite(x + 0.5, y + 0.5, c, &h);
            bool edge = false;
            const double o[4][2] = {{-0.75, 0}, {0.75, 0}, {0, -0.75}, {0, 0.75}};
            for (int i = 0; i < 4 && !edge; i++) {
                float cn[3];
                composite(x + 0.5 + o[i][0], y + 0.5 + o[i][1], cn, &hn);
                edge = (hn & 3) != (h & 3) || ((h & 3) == 3 && hn != h);
            }
            if (edge || (h & 3) == 0)
                continue;
            int d = diff(pixel(img, x, y), c);
            (*compared)++;
            *worst = d > *worst ? d : *worst;
            *over += d > 2;
        }
}

static void test_crossing_quads(void **state)
{
    (void)state;
    const float c[2][4][3] = {{{-1, -1, -slope}, {1, -1, slope}, {1, 1, slope}, {-1, 1, -slope}},
                              {{-1, -1, slope}, {1, -1, -slope}, {1, 1, -slope}, {-1, 1, slope}}};
    geo_mesh *mesh = quads(c, 2, false);
    geo_render_material m[2];
    for (int q = 0; q < 2; q++) {
        m[q] = unlit(colors[q][0], colors[q][1], colors[q][2], colors[q][3], GEO_RENDER_ALPHA_BLEND);
        m[q].double_sided = true;
    }
    int compared, worst, over;
    geo_image *img = draw(mesh, m, 2, false);
    compare(img, &compared, &worst, &over);
    print_message("  BSP order: %d pixels compared, worst %d/255, %d over 2/255\n", compared, worst, over);
    assert_true(compared > SIZE * SIZE / 4);
    assert_true(worst <= 2);
    geo_image_destroy(img);
    img = draw(mesh, m, 2, true);
    compare(img, &compared, &worst, &over);
    print_message("  per-object sort: %d pixels compared, worst %d/255, %d over 2/255\n", compared, worst, over);
    assert_true(worst > 2);
    assert_true(over > compared / 4); /* a whole side of the crossing is wrong */
    geo_image_destroy(img);
    geo_mesh_destroy(mesh);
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
        cmocka_unit_test(test_alpha_modes),
        cmocka_unit_test(test_crossing_quads),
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
