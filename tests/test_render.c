/* The GL renderer: golden images of generated shapes and a real model
 * (compared with a per-pixel tolerance and a bound on the fraction of
 * differing pixels, a diff image written on failure), plus checks that need
 * no reference: the silhouette against the mesh's triangles projected on the
 * CPU, back-face culling, the depth test, backends agreeing to the pixel,
 * and a clean error when no GL library can be loaded.
 *
 * GEO_UPDATE_GOLDEN=1 rewrites tests/golden/ from the current renderer. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/raster.h"
#include "geo/shapes.h"
#include "testutil.h"

#ifdef GEO_TEST_HAVE_RENDER
#include "render.h"

enum { SIZE = 160 };

static geo_render_context *msaa_context;  /* golden images: 4x MSAA */
static geo_render_context *plain_context; /* exact coverage: no MSAA */
static geo_renderer *msaa_renderer, *plain_renderer;

static geo_image *render(geo_render_context *ctx, geo_renderer *r, const geo_mesh *mesh,
                         const geo_render_options *o)
{
    geo_render_context_bind(ctx);
    assert_geo_ok(geo_renderer_upload(r, mesh));
    assert_geo_ok(geo_renderer_draw(r, o, SIZE, SIZE));
    geo_image *img;
    assert_geo_ok(geo_render_context_read(ctx, &img));
    return img;
}

static geo_mesh *shape(geo_shape_kind kind, const geo_shape_options *o)
{
    geo_mesh *m;
    assert_geo_ok(geo_shape_create(kind, o, &m));
    return m;
}

/* ---- golden images -------------------------------------------------------- */

#define GOLDEN_TOLERANCE 12        /* per channel, 0..255 */
#define GOLDEN_MAX_FRACTION 0.005  /* of all pixels */

static void check_golden(const char *name, const geo_image *actual)
{
    char ref_path[4096], path[4096];
    const char *src = getenv("GEO_SOURCE_DIR");
    assert_non_null(src);
    snprintf(ref_path, sizeof ref_path, "%s/tests/golden/%s.png", src, name);
    const char *update = getenv("GEO_UPDATE_GOLDEN");
    if (update && strcmp(update, "1") == 0) {
        assert_geo_ok(geo_image_write(ref_path, actual, GEO_IMAGE_PNG));
        print_message("wrote %s\n", ref_path);
        return;
    }
    geo_image *ref;
    assert_geo_ok(geo_image_read(ref_path, 0, &ref));
    assert_int_equal(ref->width, actual->width);
    assert_int_equal(ref->height, actual->height);
    assert_int_equal(ref->channels, 3);
    geo_image *diff;
    assert_geo_ok(geo_image_create(NULL, actual->width, actual->height, 3, GEO_PIXEL_U8, 0, &diff));
    size_t differing = 0;
    int worst = 0;
    for (uint32_t y = 0; y < actual->height; y++) {
        const unsigned char *a = geo_image_row(actual, y), *b = geo_image_row(ref, y);
        unsigned char *d = geo_image_row(diff, y);
        for (uint32_t x = 0; x < actual->width; x++) {
            int m = 0;
            for (int k = 0; k < 3; k++) {
                int e = abs((int)a[3 * x + k] - (int)b[3 * x + k]);
                m = e > m ? e : m;
            }
            worst = m > worst ? m : worst;
            bool bad = m > GOLDEN_TOLERANCE;
            differing += bad;
            /* Differences amplified in grey, out-of-tolerance pixels red. */
            int g = m * 4 > 255 ? 255 : m * 4;
            d[3 * x] = bad ? 255 : (unsigned char)g;
            d[3 * x + 1] = bad ? 0 : (unsigned char)g;
            d[3 * x + 2] = bad ? 0 : (unsigned char)g;
        }
    }
    double fraction = (double)differing / ((double)actual->width * actual->height);
    if (fraction > GOLDEN_MAX_FRACTION) {
        snprintf(path, sizeof path, "%s/render_%s_diff.png", getenv("GEO_TEST_TMP") ? getenv("GEO_TEST_TMP") : "/tmp",
                 name);
        geo_image_write(path, diff, GEO_IMAGE_PNG);
        char actual_path[4096];
        snprintf(actual_path, sizeof actual_path, "%s/render_%s_actual.png",
                 getenv("GEO_TEST_TMP") ? getenv("GEO_TEST_TMP") : "/tmp", name);
        geo_image_write(actual_path, actual, GEO_IMAGE_PNG);
        geo_image_destroy(diff);
        geo_image_destroy(ref);
        fail_msg("%s: %.3f%% of pixels differ by more than %d (worst %d); diff %s, render %s", name,
                 100.0 * fraction, GOLDEN_TOLERANCE, worst, path, actual_path);
    }
    geo_image_destroy(diff);
    geo_image_destroy(ref);
}

static void golden_shape(const char *name, geo_mesh *mesh, const geo_render_options *o)
{
    geo_image *img = render(msaa_context, msaa_renderer, mesh, o);
    check_golden(name, img);
    geo_image_destroy(img);
    geo_mesh_destroy(mesh);
}

static void test_golden_icosphere_flat_wireframe(void **state)
{
    (void)state;
    geo_shape_options so = geo_shape_options_default();
    so.level = 2;
    geo_render_options o = geo_render_options_default();
    o.shading = GEO_SHADING_FLAT;
    o.wireframe = true;
    golden_shape("icosphere_flat_wireframe", shape(GEO_SHAPE_ICOSPHERE, &so), &o);
}

static void test_golden_torus_smooth(void **state)
{
    (void)state;
    geo_render_options o = geo_render_options_default();
    golden_shape("torus_smooth", shape(GEO_SHAPE_TORUS, NULL), &o);
}

static void test_golden_sphere_uv_checker(void **state)
{
    (void)state;
    geo_render_options o = geo_render_options_default();
    o.uv_checker = true;
    o.view = GEO_VIEW_RIGHT;
    golden_shape("sphere_uv_checker", shape(GEO_SHAPE_SPHERE, NULL), &o);
}

static void test_golden_box_vertex_colors(void **state)
{
    (void)state;
    geo_shape_options so = geo_shape_options_default();
    so.seams = true;
    so.segments = 2;
    geo_mesh *m = shape(GEO_SHAPE_BOX, &so);
    assert_geo_ok(geo_mesh_enable_attributes(m, GEO_ATTR_COLOR));
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        for (int k = 0; k < 3; k++)
            m->colors[4 * v + k] = m->positions[3 * v + k] + 0.5f; /* the RGB cube */
        m->colors[4 * v + 3] = 1.0f;
    }
    geo_render_options o = geo_render_options_default();
    o.shading = GEO_SHADING_FLAT;
    o.has_background = true;
    o.background[0] = 1.0f;
    o.background[1] = 1.0f;
    o.background[2] = 1.0f;
    golden_shape("box_vertex_colors", m, &o);
}

static void test_golden_bunny(void **state)
{
    (void)state;
    char buf[4096];
    const char *path = test_shared_data("models/stanford-bunny.obj", buf, sizeof buf);
    if (!path)
        skip();
    geo_mesh *m;
    assert_geo_ok(geo_mesh_read(path, NULL, &m, NULL));
    geo_render_options o = geo_render_options_default();
    o.view = GEO_VIEW_FRONT;
    golden_shape("bunny_front", m, &o);
}

/* ---- checks without a reference -------------------------------------------- */

static const float green[3] = {0.0f, 1.0f, 0.0f};

static bool is_background(const unsigned char *p) { return p[0] == 0 && p[1] == 255 && p[2] == 0; }

/* Pixel centres covered by the front-facing triangles, projected on the CPU
 * with the renderer's camera (row 0 is the top row, as in images). */
static unsigned char *cpu_coverage(const geo_mesh *m, const geo_render_options *o)
{
    float view[16], proj[16];
    geo_renderer_camera(plain_renderer, o, SIZE, SIZE, view, proj);
    float *win = malloc(sizeof(float) * 3 * m->vertex_count);
    assert_non_null(win);
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        const float *p = m->positions + 3 * v;
        double e[4], c[4];
        for (int r = 0; r < 4; r++)
            e[r] = view[r] * p[0] + view[4 + r] * p[1] + view[8 + r] * p[2] + view[12 + r];
        for (int r = 0; r < 4; r++)
            c[r] = proj[r] * e[0] + proj[4 + r] * e[1] + proj[8 + r] * e[2] + proj[12 + r] * e[3];
        assert_true(c[3] > 0.0);
        win[3 * v] = (float)((c[0] / c[3] * 0.5 + 0.5) * SIZE);
        win[3 * v + 1] = (float)((c[1] / c[3] * 0.5 + 0.5) * SIZE);
    }
    unsigned char *mask = calloc(SIZE * SIZE, 1);
    assert_non_null(mask);
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *t = geo_mesh_face(m, f);
        const float *a = win + 3 * t[0], *b = win + 3 * t[1], *c = win + 3 * t[2];
        double area = (double)(b[0] - a[0]) * (c[1] - a[1]) - (double)(c[0] - a[0]) * (b[1] - a[1]);
        if (area <= 0.0)
            continue; /* back-facing: culled */
        int x0 = (int)floorf(fminf(a[0], fminf(b[0], c[0]))), x1 = (int)ceilf(fmaxf(a[0], fmaxf(b[0], c[0])));
        int y0 = (int)floorf(fminf(a[1], fminf(b[1], c[1]))), y1 = (int)ceilf(fmaxf(a[1], fmaxf(b[1], c[1])));
        for (int y = y0 < 0 ? 0 : y0; y <= y1 && y < SIZE; y++)
            for (int x = x0 < 0 ? 0 : x0; x <= x1 && x < SIZE; x++) {
                double px = x + 0.5, py = y + 0.5;
                double w0 = (double)(b[0] - a[0]) * (py - a[1]) - (double)(b[1] - a[1]) * (px - a[0]);
                double w1 = (double)(c[0] - b[0]) * (py - b[1]) - (double)(c[1] - b[1]) * (px - b[0]);
                double w2 = (double)(a[0] - c[0]) * (py - c[1]) - (double)(a[1] - c[1]) * (px - c[0]);
                if (w0 >= 0 && w1 >= 0 && w2 >= 0)
                    mask[(SIZE - 1 - y) * SIZE + x] = 1;
            }
    }
    free(win);
    return mask;
}

/* The GL silhouette equals the CPU one except on pixels whose centre lies on
 * the boundary (a mismatch must have a neighbour of the other kind). */
static void check_silhouette(const geo_mesh *m, geo_render_options o, double min_coverage)
{
    o.has_background = true;
    memcpy(o.background, green, sizeof green);
    geo_image *img = render(plain_context, plain_renderer, m, &o);
    unsigned char *mask = cpu_coverage(m, &o);
    size_t covered_gl = 0, covered_cpu = 0, interior_mismatch = 0;
    for (int y = 0; y < SIZE; y++) {
        const unsigned char *row = geo_image_row(img, (uint32_t)y);
        for (int x = 0; x < SIZE; x++) {
            bool gl = !is_background(row + 3 * x), cpu = mask[y * SIZE + x];
            covered_gl += gl;
            covered_cpu += cpu;
            if (gl == cpu)
                continue;
            bool edge = false;
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    int nx = x + dx, ny = y + dy;
                    if (nx >= 0 && ny >= 0 && nx < SIZE && ny < SIZE && mask[ny * SIZE + nx] != cpu)
                        edge = true;
                }
            interior_mismatch += !edge;
        }
    }
    print_message("silhouette: GL %zu px, CPU %zu px, %zu off the boundary\n", covered_gl, covered_cpu,
                  interior_mismatch);
    assert_int_equal(interior_mismatch, 0);
    assert_true(covered_cpu >= min_coverage * SIZE * SIZE);
    assert_true(fabs((double)covered_gl - (double)covered_cpu) <= 0.02 * (double)covered_cpu);
    free(mask);
    geo_image_destroy(img);
}

static void test_silhouette_shapes(void **state)
{
    (void)state;
    geo_render_options o = geo_render_options_default();
    geo_mesh *torus = shape(GEO_SHAPE_TORUS, NULL);
    check_silhouette(torus, o, 0.1);
    o.view = GEO_VIEW_TOP;
    check_silhouette(torus, o, 0.05); /* edge-on: a thin band */
    o.view = GEO_VIEW_FRONT;
    check_silhouette(torus, o, 0.1); /* the hole shows the background */
    geo_mesh_destroy(torus);
    geo_render_options c = geo_render_options_default();
    c.use_camera = true;
    const float eye[3] = {2.5f, -1.0f, 1.5f}, target[3] = {0.2f, 0.1f, 0.0f}, up[3] = {0, 0, 1};
    memcpy(c.eye, eye, sizeof eye);
    memcpy(c.target, target, sizeof target);
    memcpy(c.up, up, sizeof up);
    c.fov_degrees = 50.0f;
    geo_mesh *cone = shape(GEO_SHAPE_CONE, NULL);
    check_silhouette(cone, c, 0.05);
    geo_mesh_destroy(cone);
}

static void test_silhouette_bunny(void **state)
{
    (void)state;
    char buf[4096];
    const char *path = test_shared_data("models/bunny-small.obj", buf, sizeof buf);
    if (!path)
        skip();
    geo_mesh *m;
    assert_geo_ok(geo_mesh_read(path, NULL, &m, NULL));
    assert_geo_ok(geo_mesh_triangulate_fan(m));
    geo_render_options o = geo_render_options_default();
    o.view = GEO_VIEW_LEFT;
    check_silhouette(m, o, 0.1);
    geo_mesh_destroy(m);
}

static size_t coverage(const geo_image *img)
{
    size_t n = 0;
    for (uint32_t y = 0; y < img->height; y++)
        for (uint32_t x = 0; x < img->width; x++)
            n += !is_background((const unsigned char *)geo_image_row(img, y) + 3 * x);
    return n;
}

/* One triangle facing away from the camera: culled unless no_cull (§12.1). */
static void test_back_face_culling(void **state)
{
    (void)state;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    uint32_t first;
    assert_geo_ok(geo_mesh_add_vertex(m, -1, -1, 0, &first));
    assert_geo_ok(geo_mesh_add_vertex(m, 0, 1, 0, NULL));
    assert_geo_ok(geo_mesh_add_vertex(m, 1, -1, 0, NULL)); /* clockwise seen from +Z */
    const uint32_t tri[3] = {0, 1, 2};
    assert_geo_ok(geo_mesh_add_face(m, tri, 3));
    geo_render_options o = geo_render_options_default();
    o.view = GEO_VIEW_FRONT;
    o.has_background = true;
    memcpy(o.background, green, sizeof green);
    geo_image *culled = render(plain_context, plain_renderer, m, &o);
    assert_int_equal(coverage(culled), 0);
    o.no_cull = true;
    geo_image *drawn = render(plain_context, plain_renderer, m, &o);
    assert_true(coverage(drawn) > SIZE * SIZE / 8);
    o.view = GEO_VIEW_BACK; /* from behind it is a front face */
    o.no_cull = false;
    geo_image *back = render(plain_context, plain_renderer, m, &o);
    assert_int_equal(coverage(back), coverage(drawn));
    geo_image_destroy(culled);
    geo_image_destroy(drawn);
    geo_image_destroy(back);
    geo_mesh_destroy(m);
}

/* A red square in front of a green one, the far one listed last: the
 * z-buffer, not the order, decides (§12.3). Also checks vertex colours. */
static void test_depth_test(void **state)
{
    (void)state;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    const float z[2] = {0.5f, -0.5f};
    for (int q = 0; q < 2; q++) {
        assert_geo_ok(geo_mesh_add_vertex(m, -1, -1, z[q], NULL));
        assert_geo_ok(geo_mesh_add_vertex(m, 1, -1, z[q], NULL));
        assert_geo_ok(geo_mesh_add_vertex(m, 1, 1, z[q], NULL));
        assert_geo_ok(geo_mesh_add_vertex(m, -1, 1, z[q], NULL));
        const uint32_t quad[4] = {4u * q, 4u * q + 1, 4u * q + 2, 4u * q + 3};
        assert_geo_ok(geo_mesh_add_face(m, quad, 4));
    }
    assert_geo_ok(geo_mesh_enable_attributes(m, GEO_ATTR_COLOR));
    for (uint32_t v = 0; v < 8; v++) {
        float *c = m->colors + 4 * v;
        c[0] = v < 4 ? 1.0f : 0.0f;
        c[1] = v < 4 ? 0.0f : 1.0f;
        c[2] = 0.0f;
        c[3] = 1.0f;
    }
    geo_render_options o = geo_render_options_default();
    o.view = GEO_VIEW_FRONT;
    geo_image *img = render(plain_context, plain_renderer, m, &o);
    const unsigned char *centre = (const unsigned char *)geo_image_row(img, SIZE / 2) + 3 * (SIZE / 2);
    assert_true(centre[0] > centre[1] + 60);
    geo_image_destroy(img);
    o.view = GEO_VIEW_BACK;
    o.no_cull = true;
    img = render(plain_context, plain_renderer, m, &o);
    centre = (const unsigned char *)geo_image_row(img, SIZE / 2) + 3 * (SIZE / 2);
    assert_true(centre[1] > centre[0] + 60);
    geo_image_destroy(img);
    geo_mesh_destroy(m);
}

static void test_empty_mesh_is_background(void **state)
{
    (void)state;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    geo_render_options o = geo_render_options_default();
    o.has_background = true;
    memcpy(o.background, green, sizeof green);
    geo_image *img = render(plain_context, plain_renderer, m, &o);
    assert_int_equal(coverage(img), 0);
    geo_image_destroy(img);
    geo_mesh_destroy(m);
}

/* A full turn of the turntable gives the first frame back. */
static void test_spin_full_turn(void **state)
{
    (void)state;
    geo_mesh *m = shape(GEO_SHAPE_TORUS, NULL);
    geo_render_options o = geo_render_options_default();
    geo_image *a = render(msaa_context, msaa_renderer, m, &o);
    o.spin_degrees = 90.0f;
    geo_image *b = render(msaa_context, msaa_renderer, m, &o);
    o.spin_degrees = 360.0f;
    geo_image *c = render(msaa_context, msaa_renderer, m, &o);
    size_t differ_quarter = 0, differ_full = 0;
    for (uint32_t y = 0; y < SIZE; y++) {
        const unsigned char *pa = geo_image_row(a, y), *pb = geo_image_row(b, y), *pc = geo_image_row(c, y);
        for (uint32_t x = 0; x < 3 * SIZE; x++) {
            differ_quarter += abs(pa[x] - pb[x]) > 8;
            differ_full += abs(pa[x] - pc[x]) > 8;
        }
    }
    assert_true(differ_quarter > 500);
    assert_true(differ_full < 30);
    geo_image_destroy(a);
    geo_image_destroy(b);
    geo_image_destroy(c);
    geo_mesh_destroy(m);
}

/* Normals stick out of the silhouette in the overlay colour, and only with the option. */
static void test_normals_overlay(void **state)
{
    (void)state;
    geo_mesh *m = shape(GEO_SHAPE_ICOSPHERE, NULL);
    geo_render_options o = geo_render_options_default();
    o.has_background = true;
    memcpy(o.background, green, sizeof green);
    o.fov_degrees = 50.0f;
    geo_image *plain = render(plain_context, plain_renderer, m, &o);
    o.normals = true;
    geo_image *with = render(plain_context, plain_renderer, m, &o);
    size_t yellow = 0;
    for (uint32_t y = 0; y < SIZE; y++)
        for (uint32_t x = 0; x < SIZE; x++) {
            const unsigned char *p = (const unsigned char *)geo_image_row(with, y) + 3 * x;
            yellow += p[0] > 200 && p[1] > 150 && p[1] < 230 && p[2] < 80;
        }
    assert_true(coverage(with) > coverage(plain) + 20);
    assert_true(yellow > 100);
    geo_image_destroy(plain);
    geo_image_destroy(with);
    geo_mesh_destroy(m);
}

static size_t count_red(const geo_image *img)
{
    size_t n = 0;
    for (uint32_t y = 0; y < img->height; y++)
        for (uint32_t x = 0; x < img->width; x++) {
            const unsigned char *p = (const unsigned char *)geo_image_row(img, y) + 3 * x;
            n += p[0] > 120 && p[1] < 60 && p[2] < 60;
        }
    return n;
}

/* The UV checker marks the seam of a sphere built watertight (one vertex,
 * one UV at u = 0/1) and nothing on the one whose seam vertices are split. */
static void test_uv_seam_highlight(void **state)
{
    (void)state;
    geo_render_options o = geo_render_options_default();
    o.uv_checker = true;
    o.use_camera = true;
    const float eye[3] = {-3.0f, -1.0f, 0.5f}, target[3] = {0, 0, 0}, up[3] = {0, 0, 1};
    memcpy(o.eye, eye, sizeof eye);
    memcpy(o.target, target, sizeof target);
    memcpy(o.up, up, sizeof up);
    geo_shape_options so = geo_shape_options_default();
    geo_mesh *welded = shape(GEO_SHAPE_SPHERE, &so);
    so.seams = true;
    geo_mesh *split = shape(GEO_SHAPE_SPHERE, &so);
    geo_image *a = render(msaa_context, msaa_renderer, welded, &o);
    geo_image *b = render(msaa_context, msaa_renderer, split, &o);
    size_t red_welded = count_red(a), red_split = count_red(b);
    print_message("seam pixels: welded %zu, split %zu\n", red_welded, red_split);
    assert_true(red_welded > 300);
    assert_true(red_split < 10);
    geo_image_destroy(a);
    geo_image_destroy(b);
    geo_mesh_destroy(welded);
    geo_mesh_destroy(split);
}

/* EGL and OSMesa both drive llvmpipe here: the same image to the pixel. */
static void test_backends_agree(void **state)
{
    (void)state;
    geo_render_context *egl, *osmesa;
    if (geo_render_context_create(GEO_RENDER_BACKEND_EGL, SIZE, SIZE, 4, 0, &egl) != GEO_OK) {
        print_message("skip: %s\n", geo_last_error());
        skip();
    }
    if (geo_render_context_create(GEO_RENDER_BACKEND_OSMESA, SIZE, SIZE, 4, 0, &osmesa) != GEO_OK) {
        geo_render_context_destroy(egl);
        print_message("skip: %s\n", geo_last_error());
        skip();
    }
    geo_shape_options so = geo_shape_options_default();
    so.level = 2;
    geo_mesh *m = shape(GEO_SHAPE_ICOSPHERE, &so);
    geo_render_options o = geo_render_options_default();
    o.wireframe = true;
    geo_image *img[2];
    geo_render_context *ctx[2] = {egl, osmesa};
    for (int i = 0; i < 2; i++) {
        geo_renderer *r;
        geo_render_context_bind(ctx[i]);
        assert_geo_ok(geo_renderer_create(geo_render_context_gl(ctx[i]), &r));
        img[i] = render(ctx[i], r, m, &o);
        geo_renderer_destroy(r);
    }
    for (uint32_t y = 0; y < SIZE; y++)
        assert_memory_equal(geo_image_row(img[0], y), geo_image_row(img[1], y), 3 * SIZE);
    for (int i = 0; i < 2; i++) {
        geo_image_destroy(img[i]);
        geo_render_context_destroy(ctx[i]);
    }
    geo_mesh_destroy(m);
}

static void test_bad_mesh_rejected(void **state)
{
    (void)state;
    geo_mesh *m = shape(GEO_SHAPE_TORUS, NULL);
    m->positions[7] = NAN;
    geo_render_context_bind(plain_context);
    assert_int_equal(geo_renderer_upload(plain_renderer, m), GEO_ERR_INVALID_DATA);
    m->positions[7] = 0.0f;
    m->indices[5] = m->vertex_count;
    assert_int_equal(geo_renderer_upload(plain_renderer, m), GEO_ERR_INVALID_DATA);
    geo_mesh_destroy(m);
    geo_render_context *ctx;
    assert_int_equal(geo_render_context_create(GEO_RENDER_BACKEND_AUTO, 0, 10, 0, 0, &ctx), GEO_ERR_INVALID_ARGUMENT);
    assert_null(ctx);
}

/* No loadable GL library: an error naming both backends, no crash. */
static void test_no_backend(void **state)
{
    (void)state;
    setenv("GEO_RENDER_LIBEGL", "/nonexistent/libEGL.so.1", 1);
    setenv("GEO_RENDER_LIBOSMESA", "/nonexistent/libOSMesa.so.8", 1);
    geo_render_context *ctx;
    geo_status s = geo_render_context_create(GEO_RENDER_BACKEND_AUTO, 64, 64, 0, 0, &ctx);
    unsetenv("GEO_RENDER_LIBEGL");
    unsetenv("GEO_RENDER_LIBOSMESA");
    assert_int_equal(s, GEO_ERR_UNSUPPORTED);
    assert_null(ctx);
    assert_non_null(strstr(geo_last_error(), "EGL"));
    assert_non_null(strstr(geo_last_error(), "OSMesa"));
}

/* ---- polygon wireframe, grid and axes, upload order ------------------------- */

static bool is_dark(const unsigned char *p) { return p[0] < 70 && p[1] < 70 && p[2] < 80; }

/* Darkest pixel (sum of channels) in the 5x5 block around (x, y). */
static bool dark_near(const geo_image *img, uint32_t x, uint32_t y)
{
    for (uint32_t j = y - 2; j <= y + 2; j++)
        for (uint32_t i = x - 2; i <= x + 2; i++)
            if (is_dark((const unsigned char *)geo_image_row(img, j) + 3 * i))
                return true;
    return false;
}

/* Back-facing (culled) little triangles behind the square. */
static void add_filler(geo_mesh *m, uint32_t filler)
{
    for (uint32_t f = 0; f < filler; f++) {
        uint32_t base;
        float x = -0.5f + (float)(f % 100) * 0.01f, y = -0.5f + (float)(f / 100 % 100) * 0.01f;
        assert_geo_ok(geo_mesh_add_vertex(m, x, y, -0.5f, &base));
        assert_geo_ok(geo_mesh_add_vertex(m, x, y + 0.005f, -0.5f, NULL));
        assert_geo_ok(geo_mesh_add_vertex(m, x + 0.005f, y, -0.5f, NULL)); /* clockwise from +Z: culled */
        const uint32_t t[3] = {base, base + 1, base + 2};
        assert_geo_ok(geo_mesh_add_face(m, t, 3));
    }
}

/* A square facing the camera, as one quad and as its two fan triangles
 * (the same triangles the renderer makes). Only the triangle mesh shows
 * the diagonal through the centre; both show the outline. With the filler
 * first, the quad's triangles are drawn in a later batch than the first
 * (the edge bits are looked up per batch). */
static geo_mesh *square(bool as_quad, uint32_t filler, bool filler_first)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    if (filler_first)
        add_filler(m, filler);
    uint32_t b;
    assert_geo_ok(geo_mesh_add_vertex(m, -1, -1, 0, &b));
    assert_geo_ok(geo_mesh_add_vertex(m, 1, -1, 0, NULL));
    assert_geo_ok(geo_mesh_add_vertex(m, 1, 1, 0, NULL));
    assert_geo_ok(geo_mesh_add_vertex(m, -1, 1, 0, NULL));
    if (as_quad) {
        const uint32_t q[4] = {b, b + 1, b + 2, b + 3};
        assert_geo_ok(geo_mesh_add_face(m, q, 4));
    } else {
        const uint32_t t0[3] = {b, b + 1, b + 2}, t1[3] = {b, b + 2, b + 3};
        assert_geo_ok(geo_mesh_add_face(m, t0, 3));
        assert_geo_ok(geo_mesh_add_face(m, t1, 3));
    }
    if (!filler_first)
        add_filler(m, filler);
    return m;
}

static void check_square_wireframe(uint32_t filler, bool filler_first, geo_render_reorder reorder)
{
    geo_render_options o = geo_render_options_default();
    o.view = GEO_VIEW_FRONT;
    o.wireframe = true;
    o.shading = GEO_SHADING_FLAT;
    geo_renderer_set_reorder(plain_renderer, reorder);
    geo_mesh *quad = square(true, filler, filler_first), *tris = square(false, filler, filler_first);
    geo_image *a = render(plain_context, plain_renderer, quad, &o);
    geo_image *b = render(plain_context, plain_renderer, tris, &o);
    geo_renderer_set_reorder(plain_renderer, GEO_RENDER_REORDER_AUTO);
    /* The square's screen extent: its outline is dark in both images. */
    uint32_t left = SIZE, right = 0;
    for (uint32_t x = 0; x < SIZE; x++)
        if (!is_dark((const unsigned char *)geo_image_row(a, SIZE / 2) + 3 * x) &&
            ((const unsigned char *)geo_image_row(a, SIZE / 2))[3 * x] > 100) {
            left = x < left ? x : left;
            right = x > right ? x : right;
        }
    assert_true(right > left + SIZE / 4);
    assert_true(dark_near(a, left - 1, SIZE / 2) && dark_near(b, left - 1, SIZE / 2));
    /* The diagonal crosses the centre and the quarter points of the square. */
    uint32_t q = (right - left) / 4;
    assert_true(dark_near(b, SIZE / 2, SIZE / 2));
    assert_true(dark_near(b, left + q, SIZE / 2 + q) || dark_near(b, left + q, SIZE / 2 - q));
    assert_false(dark_near(a, SIZE / 2, SIZE / 2));
    assert_false(dark_near(a, left + q, SIZE / 2 + q) || dark_near(a, left + q, SIZE / 2 - q));
    geo_image_destroy(a);
    geo_image_destroy(b);
    geo_mesh_destroy(quad);
    geo_mesh_destroy(tris);
}

static void test_polygon_wireframe_hides_diagonals(void **state)
{
    (void)state;
    check_square_wireframe(0, true, GEO_RENDER_REORDER_AUTO);
    /* 40000 triangles before the square: three draw batches, reordered or
     * not; after it: the cache order moves the square, its bits move along. */
    check_square_wireframe(40000, true, GEO_RENDER_REORDER_NEVER);
    check_square_wireframe(40000, true, GEO_RENDER_REORDER_ALWAYS);
    check_square_wireframe(40000, false, GEO_RENDER_REORDER_ALWAYS);
}

static bool is_pure(const unsigned char *p, int channel)
{
    for (int c = 0; c < 3; c++)
        if (c == channel ? p[c] < 180 : p[c] > 140)
            return false;
    return true;
}

/* The grid adds pixels outside the model's silhouette (below it, from the
 * iso view), the axes add red, green and blue ones in the lower-left
 * corner, and neither changes pixels where the model is. */
static void test_grid_and_axes(void **state)
{
    (void)state;
    geo_mesh *m = shape(GEO_SHAPE_TORUS, NULL);
    geo_render_options o = geo_render_options_default();
    o.has_background = true;
    o.background[0] = o.background[1] = o.background[2] = 0.0f;
    geo_image *plain = render(plain_context, plain_renderer, m, &o);
    o.grid = true;
    geo_image *grid = render(plain_context, plain_renderer, m, &o);
    o.grid = false;
    o.axes = true;
    geo_image *axes = render(plain_context, plain_renderer, m, &o);
    size_t grid_only = 0, changed_model = 0, rgb[3] = {0, 0, 0};
    for (uint32_t y = 0; y < SIZE; y++)
        for (uint32_t x = 0; x < SIZE; x++) {
            const unsigned char *p = (const unsigned char *)geo_image_row(plain, y) + 3 * x;
            const unsigned char *g = (const unsigned char *)geo_image_row(grid, y) + 3 * x;
            const unsigned char *a = (const unsigned char *)geo_image_row(axes, y) + 3 * x;
            bool background = p[0] == 0 && p[1] == 0 && p[2] == 0;
            if (background && (g[0] | g[1] | g[2]))
                grid_only++;
            if (!background && memcmp(p, g, 3) != 0)
                changed_model++;
            if (x < SIZE / 5 && y >= SIZE - SIZE / 5)
                for (int c = 0; c < 3; c++)
                    rgb[c] += is_pure(a, c);
            else
                assert_memory_equal(p, a, 3);
        }
    assert_true(grid_only > 200);
    /* Grid lines only show in front of the model where the floor is nearer, never here: the torus lies on it. */
    assert_true(changed_model < SIZE * SIZE / 100);
    for (int c = 0; c < 3; c++)
        assert_true(rgb[c] >= 5);
    geo_image_destroy(plain);
    geo_image_destroy(grid);
    geo_image_destroy(axes);
    geo_mesh_destroy(m);
}

/* A shuffled sphere uploads in cache order (AUTO), draws the same image
 * as the order it came in, and a well-ordered one is left alone. */
static void test_upload_reorder(void **state)
{
    (void)state;
    geo_shape_options so = geo_shape_options_default();
    so.level = 4;
    geo_mesh *m = shape(GEO_SHAPE_ICOSPHERE, &so);
    uint64_t seed = 99;
    for (uint32_t i = m->face_count - 1; i > 0; i--) {
        seed = seed * 6364136223846793005ull + 1442695040888963407ull;
        uint32_t j = (uint32_t)((seed >> 33) % (i + 1)), t[3];
        memcpy(t, m->indices + 3 * (size_t)i, sizeof t);
        memcpy(m->indices + 3 * (size_t)i, m->indices + 3 * (size_t)j, sizeof t);
        memcpy(m->indices + 3 * (size_t)j, t, sizeof t);
    }
    geo_render_options o = geo_render_options_default();
    o.wireframe = true;
    geo_renderer_set_reorder(msaa_renderer, GEO_RENDER_REORDER_NEVER);
    geo_image *as_is = render(msaa_context, msaa_renderer, m, &o);
    geo_render_upload_stats st;
    geo_renderer_upload_stats(msaa_renderer, &st);
    assert_false(st.reordered);
    geo_renderer_set_reorder(msaa_renderer, GEO_RENDER_REORDER_AUTO);
    geo_image *reordered = render(msaa_context, msaa_renderer, m, &o);
    geo_renderer_upload_stats(msaa_renderer, &st);
    assert_true(st.reordered);
    assert_int_equal(st.triangles, m->face_count);
    assert_true(st.acmr_before > 2.0 && st.acmr_after < 0.8);
    size_t differ = 0;
    for (uint32_t y = 0; y < SIZE; y++)
        for (uint32_t x = 0; x < SIZE; x++) {
            const unsigned char *p = (const unsigned char *)geo_image_row(as_is, y) + 3 * x;
            const unsigned char *q = (const unsigned char *)geo_image_row(reordered, y) + 3 * x;
            for (int c = 0; c < 3; c++)
                differ += abs((int)p[c] - (int)q[c]) > 2;
        }
    assert_true(differ <= SIZE * SIZE / 1000);
    geo_image_destroy(as_is);
    geo_image_destroy(reordered);
    geo_mesh_destroy(m);
    geo_mesh *torus = shape(GEO_SHAPE_TORUS, NULL); /* generated row by row: already cache-friendly */
    geo_image *img = render(msaa_context, msaa_renderer, torus, &o);
    geo_renderer_upload_stats(msaa_renderer, &st);
    assert_false(st.reordered);
    assert_true(st.acmr_before < 1.2);
    geo_image_destroy(img);
    geo_mesh_destroy(torus);
}

static int setup(void **state)
{
    (void)state;
    geo_render_context_bind(msaa_context);
    if (geo_renderer_create(geo_render_context_gl(msaa_context), &msaa_renderer) != GEO_OK)
        return -1;
    geo_render_context_bind(plain_context);
    if (geo_renderer_create(geo_render_context_gl(plain_context), &plain_renderer) != GEO_OK)
        return -1;
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    geo_render_context_bind(msaa_context);
    geo_renderer_destroy(msaa_renderer);
    geo_render_context_bind(plain_context);
    geo_renderer_destroy(plain_renderer);
    geo_render_context_destroy(msaa_context);
    geo_render_context_destroy(plain_context);
    return 0;
}

int main(void)
{
    /* Contexts are made current in turn; the renderer binds its own objects each draw. */
    if (geo_render_context_create(GEO_RENDER_BACKEND_AUTO, SIZE, SIZE, 0, 0, &plain_context) != GEO_OK ||
        geo_render_context_create(GEO_RENDER_BACKEND_AUTO, SIZE, SIZE, 4, 0, &msaa_context) != GEO_OK) {
        printf("skip: %s\n", geo_last_error());
        geo_render_context_destroy(plain_context);
        return 77;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_golden_icosphere_flat_wireframe),
        cmocka_unit_test(test_golden_torus_smooth),
        cmocka_unit_test(test_golden_sphere_uv_checker),
        cmocka_unit_test(test_golden_box_vertex_colors),
        cmocka_unit_test(test_golden_bunny),
        cmocka_unit_test(test_silhouette_shapes),
        cmocka_unit_test(test_silhouette_bunny),
        cmocka_unit_test(test_back_face_culling),
        cmocka_unit_test(test_depth_test),
        cmocka_unit_test(test_empty_mesh_is_background),
        cmocka_unit_test(test_spin_full_turn),
        cmocka_unit_test(test_normals_overlay),
        cmocka_unit_test(test_uv_seam_highlight),
        cmocka_unit_test(test_bad_mesh_rejected),
        cmocka_unit_test(test_backends_agree),
        cmocka_unit_test(test_no_backend),
        cmocka_unit_test(test_polygon_wireframe_hides_diagonals),
        cmocka_unit_test(test_grid_and_axes),
        cmocka_unit_test(test_upload_reorder),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}

#else

int main(void)
{
    printf("skip: built without the renderer (GEO_WITH_VIEWER=OFF)\n");
    return 77;
}

#endif
