/* Material-aware rendering on real assets (book §10): Spot with its PNG, the
 * spider with its five JPEGs, and BoxTextured as .gltf, .glb and embedded
 * .gltf, rendered 256 x 256 headless. Each textured render must carry its
 * textures' colours (chromaticity histograms of the drawn pixels and of the
 * texels overlap, and the model is not grey) and differ from the same render
 * without textures. A material whose texture is missing or broken warns and
 * draws the magenta fallback. Assets that are absent skip. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "geo/image.h"
#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/scene.h"
#include "testutil.h"

#ifdef GEO_TEST_HAVE_RENDER
#include "materials.h"
#include "render.h"

enum { SIZE = 256, BINS = 8 };

static geo_render_context *context;
static geo_renderer *renderer;

typedef struct model {
    geo_mesh *mesh;
    geo_render_material_set set;
    unsigned warnings;
} model;

static void count_warning(void *user, const char *message)
{
    model *m = user;
    m->warnings++;
    print_message("  warning: %s\n", message);
}

static void load(const char *path, const char *texture, model *m)
{
    memset(m, 0, sizeof *m);
    assert_geo_ok(geo_mesh_read(path, NULL, &m->mesh, NULL));
    if (!m->mesh->normals) {
        geo_normal_options no = geo_normal_options_default();
        no.crease_angle_degrees = 40.0f;
        assert_geo_ok(geo_mesh_compute_normals(m->mesh, &no));
    }
    geo_scene *scene = NULL;
    geo_format f = geo_format_from_path(path);
    if (f == GEO_FORMAT_GLTF || f == GEO_FORMAT_GLB)
        assert_geo_ok(geo_scene_read(path, NULL, &scene, NULL));
    assert_geo_ok(geo_render_materials_load(m->mesh, path, scene, texture, 0, count_warning, m, &m->set));
    geo_scene_destroy(scene);
}

static void unload(model *m)
{
    geo_render_materials_free(&m->set);
    geo_mesh_destroy(m->mesh);
}

static geo_image *draw(const model *m, bool textures)
{
    geo_render_context_bind(context);
    geo_status s = geo_renderer_set_materials(renderer, m->set.materials, m->set.count);
    assert_true(s == GEO_OK || s == GEO_ERR_LIMIT);
    assert_geo_ok(geo_renderer_upload(renderer, m->mesh));
    geo_render_options o = geo_render_options_default();
    o.no_textures = !textures;
    assert_geo_ok(geo_renderer_draw(renderer, &o, SIZE, SIZE));
    geo_image *img;
    assert_geo_ok(geo_render_context_read(context, &img));
    return img;
}

/* The renderer's default background (render.h: a neutral grey). */
static bool is_background(const unsigned char *p)
{
    return abs(p[0] - 82) <= 2 && abs(p[1] - 87) <= 2 && abs(p[2] - 97) <= 2;
}

static double saturation(const unsigned char *p)
{
    int hi = p[0] > p[1] ? (p[0] > p[2] ? p[0] : p[2]) : (p[1] > p[2] ? p[1] : p[2]);
    int lo = p[0] < p[1] ? (p[0] < p[2] ? p[0] : p[2]) : (p[1] < p[2] ? p[1] : p[2]);
    return hi > 0 ? (double)(hi - lo) / hi : 0.0;
}

/* Chromaticity (r, g over r + g + b), which shading scales away. */
typedef struct histogram {
    double bin[BINS][BINS];
    double total;
} histogram;

static void add(histogram *h, const unsigned char *p, double weight)
{
    double sum = (double)p[0] + p[1] + p[2];
    if (sum < 30.0) /* too dark for its chromaticity to mean anything */
        return;
    int r = (int)(p[0] / sum * BINS), g = (int)(p[1] / sum * BINS);
    r = r >= BINS ? BINS - 1 : r;
    g = g >= BINS ? BINS - 1 : g;
    h->bin[r][g] += weight;
    h->total += weight;
}

/* Colours in 4 x 4 x 4 bins of RGB. */
typedef struct rgb_histogram {
    double bin[64];
    double total;
} rgb_histogram;

static void add_rgb(rgb_histogram *h, const double rgb[3], double weight)
{
    int i = 0;
    for (int k = 0; k < 3; k++) {
        int b = (int)(rgb[k] * 4.0);
        i = i * 4 + (b < 0 ? 0 : b > 3 ? 3 : b);
    }
    h->bin[i] += weight;
    h->total += weight;
}

static double rgb_intersection(const rgb_histogram *a, const rgb_histogram *b)
{
    double s = 0.0;
    for (int i = 0; i < 64; i++) {
        double x = a->bin[i] / a->total, y = b->bin[i] / b->total;
        s += x < y ? x : y;
    }
    return s;
}

/* How many of the texture's dominant colours (bins holding 5% of its
 * texels or more) are missing from `seen` (holding under a quarter of that). */
static int missing_colours(const rgb_histogram *texture, const rgb_histogram *seen)
{
    int missing = 0;
    for (int i = 0; i < 64; i++) {
        double t = texture->bin[i] / texture->total;
        if (t >= 0.05 && seen->bin[i] / seen->total < 0.25 * t)
            missing++;
    }
    return missing;
}

static double intersection(const histogram *a, const histogram *b)
{
    double s = 0.0;
    for (int i = 0; i < BINS; i++)
        for (int j = 0; j < BINS; j++) {
            double x = a->bin[i][j] / a->total, y = b->bin[i][j] / b->total;
            s += x < y ? x : y;
        }
    return s;
}

/* The texels of every decoded texture, each texture weighted alike. */
static void texture_histogram(const model *m, histogram *h, rgb_histogram *rgb)
{
    memset(h, 0, sizeof *h);
    memset(rgb, 0, sizeof *rgb);
    for (uint32_t i = 0; i < m->set.image_count; i++) {
        const geo_image *im = m->set.images[i];
        if (!im)
            continue;
        double w = 1.0 / ((double)im->width * im->height);
        for (uint32_t y = 0; y < im->height; y++) {
            const unsigned char *row = geo_image_row(im, y);
            for (uint32_t x = 0; x < im->width; x++) {
                add(h, row + 4 * x, w);
                double c[3] = {row[4 * x] / 255.0, row[4 * x + 1] / 255.0, row[4 * x + 2] / 255.0};
                add_rgb(rgb, c, w);
            }
        }
    }
}

typedef struct render_figures {
    double overlap;       /* histogram intersection with the textures' */
    double overlap_plain; /* ... of the untextured render */
    double saturation, saturation_plain; /* mean over the model's pixels */
    double differing;     /* fraction of model pixels that textures changed by more than 8/255 */
    /* The texture seen through the shading: textured / untextured pixel
     * (the same geometry, light and material colour divide out), binned in
     * RGB against the texels; the untextured render's ratio is 1 (white). */
    double albedo_overlap, albedo_overlap_plain;
    int missing, missing_plain; /* dominant texture colours absent from the render */
    uint64_t pixels;
} render_figures;

static void measure(const model *m, render_figures *f)
{
    geo_image *tex = draw(m, true), *plain = draw(m, false);
    histogram ht, hr, hp;
    rgb_histogram at, ar, ap;
    texture_histogram(m, &ht, &at);
    memset(&ar, 0, sizeof ar);
    memset(&ap, 0, sizeof ap);
    memset(&hr, 0, sizeof hr);
    memset(&hp, 0, sizeof hp);
    memset(f, 0, sizeof *f);
    uint64_t differ = 0;
    for (uint32_t y = 0; y < SIZE; y++) {
        const unsigned char *a = geo_image_row(tex, y), *b = geo_image_row(plain, y);
        for (uint32_t x = 0; x < SIZE; x++) {
            const unsigned char *pa = a + 3 * x, *pb = b + 3 * x;
            if (is_background(pa) && is_background(pb))
                continue;
            f->pixels++;
            add(&hr, pa, 1.0);
            add(&hp, pb, 1.0);
            f->saturation += saturation(pa);
            f->saturation_plain += saturation(pb);
            int d = 0;
            for (int k = 0; k < 3; k++)
                d = abs(pa[k] - pb[k]) > d ? abs(pa[k] - pb[k]) : d;
            differ += d > 8;
            if (pb[0] + pb[1] + pb[2] > 120) { /* lit enough for the ratio to be steady */
                double ratio[3], one[3] = {1.0, 1.0, 1.0};
                for (int k = 0; k < 3; k++)
                    ratio[k] = pb[k] ? (double)pa[k] / pb[k] : 0.0;
                add_rgb(&ar, ratio, 1.0);
                add_rgb(&ap, one, 1.0);
            }
        }
    }
    assert_true(f->pixels > 1000);
    f->saturation /= (double)f->pixels;
    f->saturation_plain /= (double)f->pixels;
    f->differing = (double)differ / (double)f->pixels;
    f->overlap = intersection(&hr, &ht);
    f->overlap_plain = intersection(&hp, &ht);
    f->albedo_overlap = rgb_intersection(&ar, &at);
    f->albedo_overlap_plain = rgb_intersection(&ap, &at);
    f->missing = missing_colours(&at, &ar);
    f->missing_plain = missing_colours(&at, &ap);
    print_message("  %llu model pixels; chromaticity overlap with the textures %.2f (untextured %.2f); "
                  "saturation %.3f (untextured %.3f); %.0f%% of pixels changed by textures; colours through "
                  "the shading against the texels' %.2f (untextured %.2f); dominant texture colours "
                  "missing %d (untextured %d)\n",
                  (unsigned long long)f->pixels, f->overlap, f->overlap_plain, f->saturation, f->saturation_plain,
                  100.0 * f->differing, f->albedo_overlap, f->albedo_overlap_plain, f->missing, f->missing_plain);
    geo_image_destroy(tex);
    geo_image_destroy(plain);
}

/* What every textured asset must show. */
static void check_textured(const char *path, const char *texture, uint32_t textures)
{
    model m;
    load(path, texture, &m);
    assert_int_equal(m.set.textures, textures);
    assert_int_equal(m.set.missing, 0);
    assert_int_equal(m.warnings, 0);
    render_figures f;
    measure(&m, &f);
    /* The drawn colours are the texture's: most of the chromaticity mass
     * lands where the texels' does, and much more than the grey model's. */
    assert_true(f.overlap >= 0.5);
    assert_true(f.differing >= 0.25);
    assert_true(f.albedo_overlap >= 0.5);
    /* The texture's dominant colours are drawn, all but at most one (an
     * atlas has regions no face maps, and a view shows part of the model:
     * Spot's underside, the spider's eyes are a few pixels), and fewer are
     * missing than from the untextured render, where the check fails. */
    assert_true(f.missing <= 1);
    assert_true(f.missing < f.missing_plain);
    unload(&m);
}

static const char *assimp(const char *relative, char *buf, size_t size)
{
    const char *root = getenv("ASSIMP_MODELS");
    snprintf(buf, size, "%s/%s", root ? root : "/usr/share/assimp/models", relative);
    if (access(buf, R_OK) != 0) {
        print_message("skip: %s not found (Debian assimp-testmodels)\n", buf);
        return NULL;
    }
    return buf;
}

static void test_spot(void **state)
{
    (void)state;
    char obj[4096], png[4096];
    if (!test_shared_data("models/spot/spot_triangulated.obj", obj, sizeof obj) ||
        !test_shared_data("models/spot/spot_texture.png", png, sizeof png))
        skip();
    check_textured(obj, png, 1);
}

static void test_spider(void **state)
{
    (void)state;
    char path[4096];
    if (!assimp("OBJ/spider.obj", path, sizeof path))
        skip();
    if (!geo_image_codec_available(GEO_IMAGE_CODEC_JPEG)) {
        print_message("skip: built without libjpeg\n");
        skip();
    }
    check_textured(path, NULL, 5);
}

static void test_box_textured(void **state)
{
    (void)state;
    static const char *const files[] = {"glTF2/BoxTextured-glTF/BoxTextured.gltf",
                                        "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb",
                                        "glTF2/BoxTextured-glTF-Embedded/BoxTextured.gltf"};
    char path[4096];
    if (!assimp(files[0], path, sizeof path))
        skip();
#ifndef GEO_HAVE_GLTF
    print_message("skip: built without the glTF reader\n");
    skip();
#endif
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        if (!assimp(files[i], path, sizeof path))
            continue;
        print_message("  %s\n", files[i]);
        check_textured(path, NULL, 1);
    }
}

/* Fraction of model pixels the fallback's magenta dominates. */
static double magenta_fraction(const geo_image *img)
{
    uint64_t model_pixels = 0, magenta = 0;
    for (uint32_t y = 0; y < SIZE; y++) {
        const unsigned char *r = geo_image_row(img, y);
        for (uint32_t x = 0; x < SIZE; x++) {
            const unsigned char *p = r + 3 * x;
            if (is_background(p))
                continue;
            model_pixels++;
            magenta += p[0] > 2 * p[1] + 60 && p[2] > 2 * p[1] + 60;
        }
    }
    return model_pixels ? (double)magenta / (double)model_pixels : 0.0;
}

static void copy_file(const char *from, const char *to)
{
    FILE *in = fopen(from, "rb"), *out = fopen(to, "wb");
    assert_non_null(in);
    assert_non_null(out);
    char buf[65536];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, in)) > 0)
        assert_int_equal(fwrite(buf, 1, n, out), n);
    fclose(in);
    fclose(out);
}

/* The spider beside its MTL but without its JPEGs, then with one of them
 * truncated: warnings, the fallback drawn, never a failure. */
static void test_missing_and_broken(void **state)
{
    (void)state;
    char src[4096], obj[4096], mtl[4096], dir[2048];
    if (!assimp("OBJ/spider.obj", src, sizeof src))
        skip();
    test_tmp_path("render_textures", dir, sizeof dir);
    assert_true(strlen(dir) < 1024);
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", dir, dir);
    assert_int_equal(system(cmd), 0);
    snprintf(obj, sizeof obj, "%s/spider.obj", dir);
    snprintf(mtl, sizeof mtl, "%s/spider.mtl", dir);
    copy_file(src, obj);
    char src_mtl[8192];
    snprintf(src_mtl, sizeof src_mtl, "%.*s/spider.mtl", (int)(strrchr(src, '/') - src), src);
    copy_file(src_mtl, mtl);
    model m;
    load(obj, NULL, &m);
    assert_int_equal(m.set.textures, 0);
    assert_int_equal(m.set.missing, 5);
    assert_int_equal(m.warnings, 5);
    geo_image *img = draw(&m, true);
    double missing = magenta_fraction(img);
    geo_image_destroy(img);
    img = draw(&m, false);
    double missing_off = magenta_fraction(img);
    geo_image_destroy(img);
    print_message("  textures missing: %.0f%% of the model magenta (%.0f%% with textures off)\n", 100.0 * missing,
                  100.0 * missing_off);
    assert_true(missing >= 0.2);
    assert_true(missing_off == 0.0);
    unload(&m);

    /* the body's texture truncated to half its bytes, another garbage */
    char jpg[4096];
    snprintf(jpg, sizeof jpg, "%s/SpiderTex.jpg", dir);
    char src_jpg[8192];
    snprintf(src_jpg, sizeof src_jpg, "%.*s/SpiderTex.jpg", (int)(strrchr(src, '/') - src), src);
    FILE *in = fopen(src_jpg, "rb");
    assert_non_null(in);
    static char bytes[1 << 20];
    size_t n = fread(bytes, 1, sizeof bytes, in);
    fclose(in);
    FILE *out = fopen(jpg, "wb");
    fwrite(bytes, 1, n / 2, out);
    fclose(out);
    snprintf(jpg, sizeof jpg, "%s/drkwood2.jpg", dir);
    out = fopen(jpg, "wb");
    fputs("not a JPEG at all", out);
    fclose(out);
    load(obj, NULL, &m);
    assert_int_equal(m.set.missing, 5);
    assert_int_equal(m.warnings, 5);
    img = draw(&m, true);
    assert_true(magenta_fraction(img) >= 0.2);
    geo_image_destroy(img);
    unload(&m);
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
        cmocka_unit_test(test_spot),
        cmocka_unit_test(test_spider),
        cmocka_unit_test(test_box_textured),
        cmocka_unit_test(test_missing_and_broken),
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
