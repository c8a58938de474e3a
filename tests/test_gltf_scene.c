/* The scene writer (geo_scene_write): a scene read from assimp's glTF
 * samples, written as .glb and as .gltf (+ .bin, images beside it) and read
 * back, has the same nodes (names, hierarchy, world matrices), scenes,
 * meshes and primitives (modes, materials, triangle and vertex counts,
 * positions and UVs bit-exact), materials (every field), textures,
 * samplers and image bytes; a scene built here with every material field,
 * TRS and matrix nodes, instancing, two scenes and line / point primitives
 * does the same; assimp (an independent reader) imports a written scene
 * with the counts it imports the input with; a write to a path that cannot
 * be written fails with GEO_ERR_IO and leaves nothing, an invalid reference
 * fails before anything is written. Skips cleanly without the samples. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/scene.h"
#include "internal/gltf_io.h" /* the extras' accessors, to compare their bytes */
#include "testutil.h"

#ifdef GEO_TEST_HAVE_ASSIMP
#include <assimp/cimport.h>
#include <assimp/scene.h>
#endif

#ifdef GEO_HAVE_GLTF

static const char *models_dir(void)
{
    const char *m = getenv("ASSIMP_MODELS");
    return m && *m ? m : "/usr/share/assimp/models";
}

static void mul(const double a[16], const double b[16], double out[16])
{
    for (int col = 0; col < 4; col++)
        for (int row = 0; row < 4; row++) {
            double sum = 0;
            for (int k = 0; k < 4; k++)
                sum += a[k * 4 + row] * b[col * 4 + k];
            out[col * 4 + row] = sum;
        }
}

/* Each node's world matrix (parent's world times its local matrix). */
static double *world_matrices(const geo_scene *s)
{
    uint32_t n = s->node_count;
    double *world = calloc((size_t)n * 16 + 1, sizeof *world);
    uint32_t *parent = malloc(((size_t)n + 1) * sizeof *parent);
    bool *done = calloc((size_t)n + 1, 1);
    assert_non_null(world);
    assert_non_null(parent);
    assert_non_null(done);
    for (uint32_t i = 0; i < n; i++)
        parent[i] = UINT32_MAX;
    for (uint32_t i = 0; i < n; i++)
        for (uint32_t k = 0; k < s->nodes[i].child_count; k++)
            parent[s->nodes[i].children[k]] = i;
    for (uint32_t left = n; left;) {
        left = 0;
        for (uint32_t i = 0; i < n; i++) {
            if (done[i])
                continue;
            if (parent[i] != UINT32_MAX && !done[parent[i]]) {
                left++;
                continue;
            }
            double local[16];
            geo_scene_node_matrix(&s->nodes[i], local);
            if (parent[i] == UINT32_MAX)
                memcpy(world + (size_t)i * 16, local, sizeof local);
            else
                mul(world + (size_t)parent[i] * 16, local, world + (size_t)i * 16);
            done[i] = true;
        }
    }
    free(parent);
    free(done);
    return world;
}

static void assert_same_string(const char *a, const char *b, const char *what)
{
    if (!a || !b) {
        if (a != b)
            fail_msg("%s: '%s' against '%s'", what, a ? a : "(none)", b ? b : "(none)");
        return;
    }
    if (strcmp(a, b) != 0)
        fail_msg("%s: '%s' against '%s'", what, a, b);
}

/* An image's bytes: its own, or its file's (beside the glTF it came from). */
static unsigned char *image_bytes(const geo_scene *s, const char *file, uint32_t i, size_t *size)
{
    const geo_scene_image *im = &s->images[i];
    if (im->data) {
        unsigned char *copy = malloc(im->size + 1);
        assert_non_null(copy);
        memcpy(copy, im->data, im->size);
        *size = im->size;
        return copy;
    }
    assert_non_null(im->uri);
    char path[4096];
    const char *slash = strrchr(file, '/');
    snprintf(path, sizeof path, "%.*s%s", slash ? (int)(slash - file) + 1 : 0, file, im->uri);
    FILE *in = fopen(path, "rb");
    if (!in)
        fail_msg("image %u of %s: cannot open %s", i, file, path);
    fseek(in, 0, SEEK_END);
    long n = ftell(in);
    fseek(in, 0, SEEK_SET);
    unsigned char *data = malloc((size_t)n + 1);
    assert_non_null(data);
    assert_int_equal(fread(data, 1, (size_t)n, in), (size_t)n);
    fclose(in);
    *size = (size_t)n;
    return data;
}

static void assert_same_ref(const geo_texture_ref *a, const geo_texture_ref *b)
{
    assert_int_equal(a->texture, b->texture);
    if (a->texture < 0)
        return;
    assert_int_equal(b->texcoord, 0); /* only TEXCOORD_0 is kept */
    assert_true(a->scale == b->scale);
    assert_int_equal(a->has_transform, b->has_transform);
    if (a->has_transform) {
        assert_memory_equal(a->offset, b->offset, sizeof a->offset);
        assert_true(a->rotation == b->rotation);
        assert_memory_equal(a->uv_scale, b->uv_scale, sizeof a->uv_scale);
    }
}

static bool is_triangle_mode(geo_primitive_mode m)
{
    return m == GEO_PRIMITIVE_TRIANGLES || m == GEO_PRIMITIVE_TRIANGLE_STRIP || m == GEO_PRIMITIVE_TRIANGLE_FAN;
}

/* b (written from a and read back) holds what a holds. */
static void compare_scenes(const geo_scene *a, const char *afile, const geo_scene *b, const char *bfile)
{
    assert_int_equal(a->node_count, b->node_count);
    double *wa = world_matrices(a), *wb = world_matrices(b);
    for (uint32_t i = 0; i < a->node_count; i++) {
        const geo_scene_node *na = &a->nodes[i], *nb = &b->nodes[i];
        assert_same_string(na->name, nb->name, "node name");
        assert_int_equal(na->mesh, nb->mesh);
        assert_int_equal(na->child_count, nb->child_count);
        if (na->child_count)
            assert_memory_equal(na->children, nb->children, na->child_count * sizeof *na->children);
        for (int k = 0; k < 16; k++)
            if (fabs(wa[i * 16 + k] - wb[i * 16 + k]) > 1e-9 * (1 + fabs(wa[i * 16 + k])))
                fail_msg("%s: node %u world matrix [%d]: %.17g against %.17g", bfile, i, k, wa[i * 16 + k],
                         wb[i * 16 + k]);
    }
    free(wa);
    free(wb);
    assert_int_equal(a->scene_count, b->scene_count);
    assert_int_equal(a->default_scene, b->default_scene);
    for (uint32_t i = 0; i < a->scene_count; i++) {
        assert_same_string(a->scenes[i].name, b->scenes[i].name, "scene name");
        assert_int_equal(a->scenes[i].node_count, b->scenes[i].node_count);
        if (a->scenes[i].node_count)
            assert_memory_equal(a->scenes[i].nodes, b->scenes[i].nodes, a->scenes[i].node_count * sizeof(uint32_t));
    }
    assert_int_equal(a->mesh_count, b->mesh_count);
    for (uint32_t i = 0; i < a->mesh_count; i++) {
        const geo_scene_mesh *ma = &a->meshes[i], *mb = &b->meshes[i];
        assert_same_string(ma->name, mb->name, "mesh name");
        assert_int_equal(ma->primitive_count, mb->primitive_count);
        for (uint32_t p = 0; p < ma->primitive_count; p++) {
            const geo_scene_primitive *pa = &ma->primitives[p], *pb = &mb->primitives[p];
            const geo_mesh *x = pa->mesh, *y = pb->mesh;
            if (is_triangle_mode(pa->mode))
                assert_int_equal(pb->mode, GEO_PRIMITIVE_TRIANGLES);
            else
                assert_int_equal(pb->mode, pa->mode);
            assert_int_equal(pa->material, pb->material);
            assert_int_equal(geo_mesh_triangle_count(x), geo_mesh_triangle_count(y));
            assert_int_equal(x->line_count, y->line_count);
            assert_int_equal(x->point_count, y->point_count);
            assert_int_equal(x->vertex_count, y->vertex_count);
            assert_memory_equal(x->positions, y->positions, (size_t)x->vertex_count * 3 * sizeof(float));
            assert_int_equal(!x->uvs, !y->uvs);
            if (x->uvs)
                assert_memory_equal(x->uvs, y->uvs, (size_t)x->vertex_count * 2 * sizeof(float));
            assert_int_equal(!x->normals, !y->normals);
            for (uint64_t k = 0; x->normals && k < (uint64_t)x->vertex_count * 3; k++) {
                const float *n = x->normals + k / 3 * 3;
                double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
                if (len > 1e-6 && fabs(x->normals[k] / len - y->normals[k]) > 1e-6)
                    fail_msg("%s: meshes[%u].primitives[%u] normal %llu", bfile, i, p, (unsigned long long)k);
            }
            uint32_t nx = x->indices ? x->face_offsets[x->face_count] : 0;
            assert_int_equal(nx, y->face_offsets[y->face_count]);
            if (nx)
                assert_memory_equal(x->indices, y->indices, nx * sizeof(uint32_t));
        }
    }
    assert_int_equal(a->material_count, b->material_count);
    for (uint32_t i = 0; i < a->material_count; i++) {
        const geo_scene_material *x = &a->materials[i], *y = &b->materials[i];
        assert_same_string(x->name, y->name, "material name");
        assert_memory_equal(x->base_color, y->base_color, sizeof x->base_color);
        assert_true(x->metallic == y->metallic && x->roughness == y->roughness);
        assert_memory_equal(x->emissive, y->emissive, sizeof x->emissive);
        assert_int_equal(x->alpha_mode, y->alpha_mode);
        assert_true(x->alpha_cutoff == y->alpha_cutoff);
        assert_int_equal(x->double_sided, y->double_sided);
        assert_int_equal(x->unlit, y->unlit);
        assert_same_ref(&x->base_color_texture, &y->base_color_texture);
        assert_same_ref(&x->metallic_roughness_texture, &y->metallic_roughness_texture);
        assert_same_ref(&x->normal_texture, &y->normal_texture);
        assert_same_ref(&x->occlusion_texture, &y->occlusion_texture);
        assert_same_ref(&x->emissive_texture, &y->emissive_texture);
    }
    assert_int_equal(a->sampler_count, b->sampler_count);
    for (uint32_t i = 0; i < a->sampler_count; i++) {
        const geo_scene_sampler *x = &a->samplers[i], *y = &b->samplers[i];
        assert_same_string(x->name, y->name, "sampler name");
        assert_int_equal(x->mag_filter, y->mag_filter);
        assert_int_equal(x->min_filter, y->min_filter);
        assert_int_equal(x->wrap_s, y->wrap_s);
        assert_int_equal(x->wrap_t, y->wrap_t);
    }
    assert_int_equal(a->texture_count, b->texture_count);
    for (uint32_t i = 0; i < a->texture_count; i++) {
        assert_same_string(a->textures[i].name, b->textures[i].name, "texture name");
        assert_int_equal(a->textures[i].image, b->textures[i].image);
        assert_int_equal(a->textures[i].sampler, b->textures[i].sampler);
    }
    assert_int_equal(a->image_count, b->image_count);
    for (uint32_t i = 0; i < a->image_count; i++) {
        size_t na, nb;
        unsigned char *da = image_bytes(a, afile, i, &na), *db = image_bytes(b, bfile, i, &nb);
        if (na != nb || memcmp(da, db, na) != 0)
            fail_msg("%s: image %u: %zu bytes against %zu of %s, or other bytes", bfile, i, nb, na, afile);
        free(da);
        free(db);
    }
}

static geo_scene *read_scene(const char *path)
{
    geo_scene *s = NULL;
    assert_geo_ok(geo_scene_read(path, NULL, &s, NULL));
    return s;
}

static bool exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* ---- assimp's samples through the writer ----------------------------------- */

static const char *const samples[] = {
    "2CylinderEngine-glTF-Binary/2CylinderEngine.glb",
    "BoxTextured-glTF/BoxTextured.gltf",
    "BoxTextured-glTF-Binary/BoxTextured.glb",
    "BoxTextured-glTF-Embedded/BoxTextured.gltf",
    "BoxTexcoords-glTF/boxTexcoords.gltf",
    "textureTransform/TextureTransformTest.gltf",
    "simple_skin/simple_skin.gltf",
    "cameras/Cameras.gltf",
};

static void test_round_trip_samples(void **state)
{
    (void)state;
    char probe[4096];
    snprintf(probe, sizeof probe, "%s/glTF2/%s", models_dir(), samples[0]);
    if (!exists(probe)) {
        printf("%s missing (Debian package assimp-testmodels): skipped\n", probe);
        skip();
    }
    for (size_t i = 0; i < sizeof samples / sizeof *samples; i++) {
        char in[4096], dir[4096], out[4096 + 64];
        snprintf(in, sizeof in, "%s/glTF2/%s", models_dir(), samples[i]);
        geo_scene *a = read_scene(in);
        for (int glb = 0; glb < 2; glb++) {
            char name[64];
            snprintf(name, sizeof name, "scene_rt_%zu_%d", i, glb);
            test_tmp_path(name, dir, sizeof dir);
            mkdir(dir, 0755);
            snprintf(out, sizeof out, "%s/out.%s", dir, glb ? "glb" : "gltf");
            geo_write_options o = geo_write_options_default();
            o.source_path = in;
            assert_geo_ok(geo_scene_write(out, a, &o));
            geo_scene *b = read_scene(out);
            compare_scenes(a, in, b, out);
            if (glb) /* a .glb is one file: every image embedded */
                for (uint32_t k = 0; k < b->image_count; k++)
                    assert_non_null(b->images[k].data);
            geo_scene_destroy(b);
        }
        geo_scene_destroy(a);
    }
}

/* ---- a scene with every field ---------------------------------------------- */

static char *text_copy(const char *s)
{
    char *p = strdup(s);
    assert_non_null(p);
    return p;
}

static geo_mesh *quad(void)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    assert_geo_ok(geo_mesh_enable_attributes(m, GEO_ATTR_NORMAL | GEO_ATTR_UV));
    assert_geo_ok(geo_mesh_add_vertices(m, 4, NULL));
    const float p[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0.1f};
    const float uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};
    memcpy(m->positions, p, sizeof p);
    memcpy(m->uvs, uv, sizeof uv);
    for (int i = 0; i < 4; i++)
        m->normals[i * 3 + 2] = 1;
    const uint32_t tri[6] = {0, 1, 2, 0, 2, 3};
    assert_geo_ok(geo_mesh_add_faces(m, tri, 2, 3));
    return m;
}

static geo_scene *made_scene(void)
{
    geo_scene *s;
    assert_geo_ok(geo_scene_create(NULL, &s));
    s->node_count = 4;
    s->nodes = calloc(4, sizeof *s->nodes);
    for (int i = 0; i < 4; i++)
        geo_scene_node_init(&s->nodes[i]);
    s->nodes[0].name = text_copy("root");
    s->nodes[0].translation[0] = 1.5f, s->nodes[0].translation[2] = -2;
    s->nodes[0].rotation[1] = 0.6f, s->nodes[0].rotation[3] = 0.8f;
    s->nodes[0].scale[0] = 2, s->nodes[0].scale[1] = 0.5f;
    s->nodes[0].child_count = 2;
    s->nodes[0].children = malloc(2 * sizeof(uint32_t));
    s->nodes[0].children[0] = 1, s->nodes[0].children[1] = 2;
    s->nodes[1].name = text_copy("matrix instance");
    s->nodes[1].mesh = 0;
    s->nodes[1].has_matrix = true;
    s->nodes[1].matrix[12] = 3, s->nodes[1].matrix[0] = -1; /* a mirror */
    s->nodes[2].mesh = 0; /* the same mesh again: instancing */
    s->nodes[2].translation[1] = 4;
    s->nodes[3].name = text_copy("elsewhere");
    s->nodes[3].mesh = 1;
    s->scene_count = 2;
    s->scenes = calloc(2, sizeof *s->scenes);
    s->scenes[0].name = text_copy("first");
    s->scenes[0].node_count = 1;
    s->scenes[0].nodes = malloc(sizeof(uint32_t));
    s->scenes[0].nodes[0] = 0;
    s->scenes[1].node_count = 1;
    s->scenes[1].nodes = malloc(sizeof(uint32_t));
    s->scenes[1].nodes[0] = 3;
    s->default_scene = 1;

    s->mesh_count = 2;
    s->meshes = calloc(2, sizeof *s->meshes);
    s->meshes[0].name = text_copy("quad and strip");
    s->meshes[0].primitive_count = 3;
    s->meshes[0].primitives = calloc(3, sizeof *s->meshes[0].primitives);
    geo_scene_primitive *p = s->meshes[0].primitives;
    p[0].mesh = quad();
    p[0].material = 0;
    p[0].mode = GEO_PRIMITIVE_TRIANGLES;
    p[0].vertex_source = GEO_SCENE_NONE;
    p[1].mesh = quad(); /* the same vertices: shares its accessors */
    p[1].material = 1;
    p[1].mode = GEO_PRIMITIVE_TRIANGLES;
    p[1].vertex_source = 0;
    geo_mesh *strip = quad();
    geo_mesh_clear(strip);
    assert_geo_ok(geo_mesh_add_vertices(strip, 3, NULL));
    strip->positions[3] = 1, strip->positions[7] = 1;
    const uint32_t line[3] = {0, 1, 2};
    assert_geo_ok(geo_mesh_add_line(strip, line, 3));
    p[2].mesh = strip;
    p[2].material = GEO_SCENE_NONE;
    p[2].mode = GEO_PRIMITIVE_LINE_STRIP;
    p[2].vertex_source = GEO_SCENE_NONE;
    s->meshes[1].primitive_count = 1;
    s->meshes[1].primitives = calloc(1, sizeof *s->meshes[1].primitives);
    geo_mesh *points;
    assert_geo_ok(geo_mesh_create(NULL, &points));
    assert_geo_ok(geo_mesh_add_vertices(points, 2, NULL));
    points->positions[0] = -1;
    assert_geo_ok(geo_mesh_add_point(points, 0));
    assert_geo_ok(geo_mesh_add_point(points, 1));
    s->meshes[1].primitives[0].mesh = points;
    s->meshes[1].primitives[0].material = 1;
    s->meshes[1].primitives[0].mode = GEO_PRIMITIVE_POINTS;
    s->meshes[1].primitives[0].vertex_source = GEO_SCENE_NONE;

    s->material_count = 2;
    s->materials = calloc(2, sizeof *s->materials);
    geo_scene_material *m = &s->materials[0];
    geo_scene_material_init(m);
    m->name = text_copy("everything");
    m->base_color[0] = 0.25f, m->base_color[3] = 0.75f;
    m->base_color_texture.texture = 0;
    m->base_color_texture.has_transform = true;
    m->base_color_texture.offset[0] = 0.5f, m->base_color_texture.rotation = 0.25f;
    m->base_color_texture.uv_scale[1] = 2;
    m->metallic = 0.3f, m->roughness = 0.7f;
    m->metallic_roughness_texture.texture = 0;
    m->normal_texture.texture = 0, m->normal_texture.scale = 0.5f;
    m->occlusion_texture.texture = 0, m->occlusion_texture.scale = 0.25f;
    m->emissive[0] = 1, m->emissive[2] = 0.125f;
    m->emissive_texture.texture = 0;
    m->alpha_mode = GEO_ALPHA_MASK;
    m->alpha_cutoff = 0.3f;
    m->double_sided = true;
    geo_scene_material_init(&s->materials[1]);
    s->materials[1].unlit = true;
    s->materials[1].alpha_mode = GEO_ALPHA_BLEND;

    s->sampler_count = 1;
    s->samplers = calloc(1, sizeof *s->samplers);
    s->samplers[0].name = text_copy("clamped");
    s->samplers[0].mag_filter = 9729, s->samplers[0].min_filter = 9987;
    s->samplers[0].wrap_s = 33071, s->samplers[0].wrap_t = 33648;
    s->texture_count = 1;
    s->textures = calloc(1, sizeof *s->textures);
    s->textures[0].name = text_copy("the texture");
    s->textures[0].image = 0, s->textures[0].sampler = 0;
    s->image_count = 1;
    s->images = calloc(1, sizeof *s->images);
    static const unsigned char png[] = "\x89PNG\r\n\x1a\n not decoded by anyone, kept as it is";
    s->images[0].data = malloc(sizeof png);
    memcpy(s->images[0].data, png, sizeof png);
    s->images[0].size = sizeof png;
    s->images[0].mime_type = text_copy("image/png");
    s->images[0].name = text_copy("pixels.png");
    s->images[0].buffer_view = GEO_SCENE_NONE;
    return s;
}

static bool has_extension(const geo_scene *s, const char *name)
{
    for (uint32_t i = 0; i < s->extensions_used_count; i++)
        if (strcmp(s->extensions_used[i], name) == 0)
            return true;
    return false;
}

static void test_made_scene(void **state)
{
    (void)state;
    geo_scene *a = made_scene();
    for (int glb = 0; glb < 2; glb++) {
        char dir[4096], out[4096 + 64];
        test_tmp_path(glb ? "scene_made_glb" : "scene_made_gltf", dir, sizeof dir);
        mkdir(dir, 0755);
        snprintf(out, sizeof out, "%s/made.%s", dir, glb ? "glb" : "gltf");
        assert_geo_ok(geo_scene_write(out, a, NULL));
        geo_scene *b = read_scene(out);
        compare_scenes(a, out, b, out);
        assert_true(has_extension(b, "KHR_materials_unlit"));
        assert_true(has_extension(b, "KHR_texture_transform"));
        /* the two primitives with the same vertices read back sharing them */
        assert_int_equal(b->meshes[0].primitives[1].vertex_source, 0);
        if (!glb) { /* the image's bytes as a file beside the .gltf, under its name */
            char image[4096 + 64];
            snprintf(image, sizeof image, "%s/pixels.png", dir);
            assert_true(exists(image));
            assert_non_null(b->images[0].uri);
        }
        geo_scene_destroy(b);
    }
    geo_scene_destroy(a);
}

/* ---- bad output ------------------------------------------------------------ */

static void test_bad_output(void **state)
{
    (void)state;
    geo_scene *a = made_scene();
    char file[4096], out[4096 + 64];
    test_tmp_path("scene_not_a_dir", file, sizeof file);
    FILE *f = fopen(file, "w");
    assert_non_null(f);
    fclose(f);
    for (int glb = 0; glb < 2; glb++) {
        snprintf(out, sizeof out, "%s/x.%s", file, glb ? "glb" : "gltf");
        assert_int_equal(geo_scene_write(out, a, NULL), GEO_ERR_IO);
        assert_false(exists(out));
    }
    /* other formats are the flattened scene's */
    test_tmp_path("scene_as.obj", out, sizeof out);
    assert_int_equal(geo_scene_write(out, a, NULL), GEO_ERR_UNSUPPORTED);
    assert_false(exists(out));
    /* a reference out of range is refused before anything is written */
    a->nodes[0].children[1] = 99;
    test_tmp_path("scene_bad_ref.glb", out, sizeof out);
    assert_int_equal(geo_scene_write(out, a, NULL), GEO_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(geo_last_error(), "nodes[0]: child 99"));
    assert_false(exists(out));
    a->nodes[0].children[1] = 2;
    geo_scene_destroy(a);
}

/* ---- assimp reads what was written ------------------------------------------ */

#ifdef GEO_TEST_HAVE_ASSIMP
static unsigned count_nodes(const struct aiNode *n)
{
    unsigned c = 1;
    for (unsigned i = 0; i < n->mNumChildren; i++)
        c += count_nodes(n->mChildren[i]);
    return c;
}
#endif

static void test_assimp_peer(void **state)
{
    (void)state;
#ifndef GEO_TEST_HAVE_ASSIMP
    printf("assimp (libassimp-dev) not found at configure time: skipped\n");
    skip();
#else
    char probe[4096];
    snprintf(probe, sizeof probe, "%s/glTF2/%s", models_dir(), samples[0]);
    if (!exists(probe)) {
        printf("%s missing (Debian package assimp-testmodels): skipped\n", probe);
        skip();
    }
    for (size_t i = 0; i < 4; i++) {
        char in[4096], out[4096];
        snprintf(in, sizeof in, "%s/glTF2/%s", models_dir(), samples[i]);
        char name[64];
        snprintf(name, sizeof name, "scene_assimp_%zu.glb", i);
        test_tmp_path(name, out, sizeof out);
        geo_scene *a = read_scene(in);
        geo_write_options o = geo_write_options_default();
        o.source_path = in;
        assert_geo_ok(geo_scene_write(out, a, &o));
        geo_scene_destroy(a);
        const struct aiScene *x = aiImportFile(in, 0), *y = aiImportFile(out, 0);
        assert_non_null(x);
        if (!y)
            fail_msg("assimp cannot import %s: %s", out, aiGetErrorString());
        printf("%s: assimp: %u meshes, %u nodes, %u materials, %u textures; written: %u, %u, %u, %u\n", samples[i],
               x->mNumMeshes, count_nodes(x->mRootNode), x->mNumMaterials, x->mNumTextures, y->mNumMeshes,
               count_nodes(y->mRootNode), y->mNumMaterials, y->mNumTextures);
        assert_int_equal(x->mNumMeshes, y->mNumMeshes);
        assert_int_equal(count_nodes(x->mRootNode), count_nodes(y->mRootNode));
        assert_int_equal(x->mNumMaterials, y->mNumMaterials);
        for (unsigned m = 0; m < x->mNumMeshes; m++) {
            assert_int_equal(x->mMeshes[m]->mNumVertices, y->mMeshes[m]->mNumVertices);
            assert_int_equal(x->mMeshes[m]->mNumFaces, y->mMeshes[m]->mNumFaces);
        }
        aiReleaseImport(x);
        aiReleaseImport(y);
    }
#endif
}

/* ---- animations, skins and morph targets, verbatim ---------------------------- */

static const char *const animated[] = {
    "simple_skin/simple_skin.gltf",
    "glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf",
};

static void test_extras(void **state)
{
    (void)state;
    char probe[4096];
    snprintf(probe, sizeof probe, "%s/glTF2/%s", models_dir(), animated[0]);
    if (!exists(probe)) {
        printf("%s missing (Debian package assimp-testmodels): skipped\n", probe);
        skip();
    }
    for (size_t i = 0; i < sizeof animated / sizeof *animated; i++) {
        char in[4096], out[4096];
        snprintf(in, sizeof in, "%s/glTF2/%s", models_dir(), animated[i]);
        geo_scene *a = read_scene(in);
        geo_scene_extras *x = NULL;
        assert_geo_ok(geo_scene_extras_read(in, NULL, &x));
        assert_non_null(x);
        printf("%s: %s\n", animated[i], geo_scene_extras_description(x));
        assert_non_null(strstr(geo_scene_extras_description(x), "1 animation"));
        assert_true(geo_scene_extras_fit(x, a));
        char name[64];
        snprintf(name, sizeof name, "scene_extras_%zu.glb", i);
        test_tmp_path(name, out, sizeof out);
        assert_geo_ok(geo_scene_write_extras(out, a, x, NULL));
        /* written again from what was written: the same extras */
        geo_scene *b = read_scene(out);
        compare_scenes(a, in, b, out);
        geo_scene_extras *y = NULL;
        assert_geo_ok(geo_scene_extras_read(out, NULL, &y));
        assert_non_null(y);
        assert_string_equal(geo_scene_extras_description(x), geo_scene_extras_description(y));
        assert_int_equal(x->accessor_count, y->accessor_count);
        for (uint32_t k = 0; k < x->accessor_count; k++) {
            assert_int_equal(x->accessors[k].size, y->accessors[k].size);
            assert_memory_equal(x->accessors[k].data, y->accessors[k].data, x->accessors[k].size);
        }
#ifdef GEO_TEST_HAVE_ASSIMP
        const struct aiScene *p = aiImportFile(in, 0), *q = aiImportFile(out, 0);
        assert_non_null(p);
        if (!q)
            fail_msg("assimp cannot import %s: %s", out, aiGetErrorString());
        printf("  assimp: %u animations, %u meshes; written: %u, %u\n", p->mNumAnimations, p->mNumMeshes,
               q->mNumAnimations, q->mNumMeshes);
        assert_int_equal(p->mNumAnimations, q->mNumAnimations);
        assert_int_equal(p->mNumMeshes, q->mNumMeshes);
        for (unsigned m = 0; m < p->mNumMeshes; m++) {
            assert_int_equal(p->mMeshes[m]->mNumBones, q->mMeshes[m]->mNumBones);
            assert_int_equal(p->mMeshes[m]->mNumAnimMeshes, q->mMeshes[m]->mNumAnimMeshes);
        }
        for (unsigned k = 0; k < p->mNumAnimations; k++)
            assert_int_equal(p->mAnimations[k]->mNumChannels + p->mAnimations[k]->mNumMorphMeshChannels,
                             q->mAnimations[k]->mNumChannels + q->mAnimations[k]->mNumMorphMeshChannels);
        aiReleaseImport(p);
        aiReleaseImport(q);
#endif
        /* a scene whose primitives changed does not take them */
        geo_mesh *g = a->meshes[0].primitives[0].mesh;
        uint32_t v;
        assert_geo_ok(geo_mesh_add_vertex(g, 0, 0, 0, &v));
        assert_false(geo_scene_extras_fit(x, a));
        snprintf(name, sizeof name, "scene_extras_bad_%zu.glb", i);
        test_tmp_path(name, out, sizeof out);
        assert_int_equal(geo_scene_write_extras(out, a, x, NULL), GEO_ERR_INVALID_ARGUMENT);
        assert_false(exists(out));
        /* geometry changed: what refers to vertices goes, node animations stay */
        char dropped[600];
        bool left = geo_scene_extras_drop_geometry(y, dropped, sizeof dropped);
        printf("  dropped %s; left: %s\n", dropped, left ? geo_scene_extras_description(y) : "nothing");
        assert_int_equal(left, i == 0); /* simple_skin's animation turns a joint, the cube's drives its weights */
        if (left) {
            assert_true(geo_scene_extras_fit(y, a)); /* refers to no vertex any more */
            assert_string_equal(dropped, "1 skin (#0)");
            assert_int_equal(y->accessor_count, 2); /* the animation's input and output */
        } else {
            assert_non_null(strstr(dropped, "morph targets of 1 mesh (Cube)"));
        }
        geo_scene_extras_destroy(y);
        geo_scene_extras_destroy(x);
        geo_scene_destroy(b);
        geo_scene_destroy(a);
    }
    /* a file with none has none */
    snprintf(probe, sizeof probe, "%s/glTF2/%s", models_dir(), samples[1]);
    geo_scene_extras *none = (geo_scene_extras *)1;
    assert_geo_ok(geo_scene_extras_read(probe, NULL, &none));
    assert_null(none);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip_samples),
        cmocka_unit_test(test_extras),
        cmocka_unit_test(test_made_scene),
        cmocka_unit_test(test_bad_output),
        cmocka_unit_test(test_assimp_peer),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

#else

static void test_without_gltf(void **state)
{
    (void)state;
    geo_scene *s;
    assert_geo_ok(geo_scene_create(NULL, &s));
    char out[4096];
    test_tmp_path("scene_no_gltf.glb", out, sizeof out);
    assert_int_equal(geo_scene_write(out, s, NULL), GEO_ERR_UNSUPPORTED);
    geo_scene_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_without_gltf)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}

#endif
