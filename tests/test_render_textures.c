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
    if (!geo_image_codec_available(GEO_IMAGE_CODEC_PNG)) {
        print_message("skip: built without libpng\n");
        skip();
    }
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

/* ---- MIP selection (§10.4) --------------------------------------------------
 * A plane receding from the eye, textured with three checkers: red in 1-texel
 * cells, green in 2, blue in 4. MIP level k averages 2^k x 2^k blocks, so at
 * level 0 every channel is black or white, at level 1 red is grey, at level
 * 2 green too, from level 3 all three: the level each pixel was sampled from
 * can be read off its colour. Nearest-level sampling must pick the level
 * nearest log2 of the texel footprint (GL's lambda), computed here from the
 * camera's rays through neighbouring pixels. Lighting and specular divide
 * out: T = (textured - black) / (white - black), from three renders. */

enum { MIP_TEX = 64 };

static geo_mesh *receding_plane(void)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    const float p[4][3] = {{-20, 0, 2}, {20, 0, 2}, {20, 0, -60}, {-20, 0, -60}};
    for (int i = 0; i < 4; i++) {
        uint32_t v;
        assert_geo_ok(geo_mesh_add_vertex(m, p[i][0], p[i][1], p[i][2], &v));
    }
    assert_geo_ok(geo_mesh_enable_attributes(m, GEO_ATTR_NORMAL | GEO_ATTR_UV));
    for (int i = 0; i < 4; i++) {
        m->normals[3 * i + 1] = 1.0f;
        m->uvs[2 * i] = p[i][0] * 0.5f; /* half a texture per world unit */
        m->uvs[2 * i + 1] = p[i][2] * 0.5f;
    }
    const uint32_t a[3] = {0, 1, 2}, b[3] = {0, 2, 3};
    assert_geo_ok(geo_mesh_add_face(m, a, 3));
    assert_geo_ok(geo_mesh_add_face(m, b, 3));
    return m;
}

static const float mip_eye[3] = {0.0f, 0.5f, 1.5f}, mip_target[3] = {0.0f, 0.0f, -3.0f}, mip_up[3] = {0, 1, 0};
#define MIP_FOV 35.0f

static geo_image *draw_plane(const geo_mesh *plane, const geo_render_material *material, bool textures)
{
    geo_render_context_bind(context);
    assert_geo_ok(geo_renderer_set_materials(renderer, material, 1));
    assert_geo_ok(geo_renderer_upload(renderer, plane));
    geo_render_options o = geo_render_options_default();
    o.use_camera = true;
    memcpy(o.eye, mip_eye, sizeof o.eye);
    memcpy(o.target, mip_target, sizeof o.target);
    memcpy(o.up, mip_up, sizeof o.up);
    o.fov_degrees = MIP_FOV;
    o.no_cull = true;
    o.no_textures = !textures;
    assert_geo_ok(geo_renderer_draw(renderer, &o, SIZE, SIZE));
    geo_image *img;
    assert_geo_ok(geo_render_context_read(context, &img));
    return img;
}

/* Texel coordinates where the ray through image point (x, y) (pixels from the
 * top left) meets the plane y = 0; false above the horizon. */
static bool texel_at(double x, double y, double out[2])
{
    double f[3], s[3], u[3];
    double len = 0.0;
    for (int k = 0; k < 3; k++)
        f[k] = mip_target[k] - mip_eye[k], len += f[k] * f[k];
    for (int k = 0; k < 3; k++)
        f[k] /= sqrt(len);
    s[0] = f[1] * mip_up[2] - f[2] * mip_up[1], s[1] = f[2] * mip_up[0] - f[0] * mip_up[2],
    s[2] = f[0] * mip_up[1] - f[1] * mip_up[0];
    len = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (int k = 0; k < 3; k++)
        s[k] /= len;
    u[0] = s[1] * f[2] - s[2] * f[1], u[1] = s[2] * f[0] - s[0] * f[2], u[2] = s[0] * f[1] - s[1] * f[0];
    double t = tan(0.5 * MIP_FOV * 3.14159265358979 / 180.0);
    double nx = (2.0 * x / SIZE - 1.0) * t, ny = (1.0 - 2.0 * y / SIZE) * t;
    double d[3];
    for (int k = 0; k < 3; k++)
        d[k] = f[k] + nx * s[k] + ny * u[k];
    if (d[1] >= -1e-9)
        return false;
    double hit = -mip_eye[1] / d[1];
    out[0] = (mip_eye[0] + hit * d[0]) * 0.5 * MIP_TEX;
    out[1] = (mip_eye[2] + hit * d[2]) * 0.5 * MIP_TEX;
    return true;
}

/* GL's lambda at a pixel: log2 of the longer of the texel-space steps to
 * the next pixel across and down. */
static bool lambda_at(uint32_t px, uint32_t py, double *lambda)
{
    double c[2], r[2], d[2];
    if (!texel_at(px + 0.5, py + 0.5, c) || !texel_at(px + 1.5, py + 0.5, r) || !texel_at(px + 0.5, py + 1.5, d))
        return false;
    double ax = hypot(r[0] - c[0], r[1] - c[1]), ay = hypot(d[0] - c[0], d[1] - c[1]);
    *lambda = log2(ax > ay ? ax : ay);
    return true;
}

static void test_mip_selection(void **state)
{
    (void)state;
    geo_image *tex;
    assert_geo_ok(geo_image_create(NULL, MIP_TEX, MIP_TEX, 4, GEO_PIXEL_U8, 0, &tex));
    for (uint32_t y = 0; y < MIP_TEX; y++) {
        unsigned char *row = geo_image_row(tex, y);
        for (uint32_t x = 0; x < MIP_TEX; x++) {
            row[4 * x] = ((x + y) & 1) ? 255 : 0;
            row[4 * x + 1] = ((x / 2 + y / 2) & 1) ? 255 : 0;
            row[4 * x + 2] = ((x / 4 + y / 4) & 1) ? 255 : 0;
            row[4 * x + 3] = 255;
        }
    }
    geo_mesh *plane = receding_plane();
    geo_render_material m;
    geo_render_material_init(&m);
    m.texture = tex;
    m.texture_srgb = false; /* the averages stay exact: grey is 0.5, drawn 0.735 */
    m.mag_filter = 0x2600;  /* GL_NEAREST */
    m.min_filter = 0x2700;  /* GL_NEAREST_MIPMAP_NEAREST: one level per pixel */
    geo_image *textured = draw_plane(plane, &m, true), *white = draw_plane(plane, &m, false);
    geo_render_material black = m;
    black.color[0] = black.color[1] = black.color[2] = 0.0f;
    black.texture = NULL;
    geo_image *dark = draw_plane(plane, &black, false);
    uint64_t checked = 0, agree = 0, agree_shifted = 0, unreadable = 0, per_level[4] = {0, 0, 0, 0};
    for (uint32_t py = 0; py < SIZE; py++) {
        const unsigned char *a = geo_image_row(textured, py), *b = geo_image_row(white, py),
                            *c = geo_image_row(dark, py);
        for (uint32_t px = 0; px < SIZE; px++) {
            double lambda;
            if (!lambda_at(px, py, &lambda) || lambda > 6.0)
                continue;
            int level = 0, k;
            bool readable = true;
            for (k = 0; k < 3; k++) {
                int lit = b[3 * px + k] - c[3 * px + k];
                if (lit < 60) {
                    readable = false;
                    break;
                }
                double t = (double)(a[3 * px + k] - c[3 * px + k]) / lit;
                bool grey = t > 0.6 && t < 0.87, binary = t < 0.2 || t > 0.92;
                if (!grey && !binary) {
                    readable = false;
                    break;
                }
                /* channel k is grey from level k + 1 on */
                if (grey && level == k)
                    level = k + 1;
                else if (grey != (level > k))
                    readable = false;
            }
            if (!readable) {
                unreadable++;
                continue;
            }
            /* the level GL's nearest-level rule picks, seen only up to 3 */
            double expect = lambda <= 0.5 ? 0.0 : ceil(lambda + 0.5) - 1.0;
            if (expect > 3.0)
                expect = 3.0;
            checked++;
            per_level[level]++;
            /* the rule's level, or within 0.6 of lambda (a rasteriser's
             * lambda comes from 2 x 2 pixel quads, not from each pixel) */
            double off = fabs((double)level - (lambda < 3.0 ? lambda : 3.0));
            agree += level == (int)expect || off <= 0.6;
            /* the same check against a footprint one level off must fail */
            double shifted = lambda + 1.0 < 3.0 ? lambda + 1.0 : 3.0;
            double expect_shifted = lambda + 1.0 <= 0.5 ? 0.0 : fmin(ceil(lambda + 1.5) - 1.0, 3.0);
            agree_shifted += level == (int)expect_shifted || fabs((double)level - shifted) <= 0.6;
        }
    }
    print_message("  MIP levels read at %llu pixels (%llu unreadable; levels 0, 1, 2, 3+ at %llu, %llu, %llu, %llu): "
                  "%.2f%% at the level nearest log2 of the footprint (%.2f%% with a footprint twice as large)\n",
                  (unsigned long long)checked, (unsigned long long)unreadable, (unsigned long long)per_level[0],
                  (unsigned long long)per_level[1], (unsigned long long)per_level[2], (unsigned long long)per_level[3],
                  100.0 * (double)agree / (double)checked, 100.0 * (double)agree_shifted / (double)checked);
    assert_true(checked > 10000);
    assert_true((double)agree_shifted < 0.8 * (double)checked);
    for (int k = 0; k < 4; k++)
        assert_true(per_level[k] > 500); /* every level is seen, so each transition is tested */
    assert_true((double)agree >= 0.97 * (double)checked);
    geo_image_destroy(textured);
    geo_image_destroy(white);
    geo_image_destroy(dark);
    geo_image_destroy(tex);
    geo_mesh_destroy(plane);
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
        cmocka_unit_test(test_mip_selection),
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
