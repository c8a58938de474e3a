/* The glTF reader: accessor decoding (every component type, normalized,
 * byteStride, sparse), primitive modes, scenes and transforms, materials,
 * and bad input (truncated GLB, chunk lengths beyond the file, accessors
 * beyond their buffer view, byte sizes that overflow, cyclic nodes, non-finite
 * matrices, bad base64, unknown required extensions, a missing .bin), each
 * a clean error naming the JSON path. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/draco.h"
#include "geo/io.h"
#include "geo/scene.h"
#include "testutil.h"

#ifdef GEO_HAVE_GLTF
#include "internal/gltf.h"

static geo_gltf_ctx test_ctx(void)
{
    geo_gltf_ctx c;
    memset(&c, 0, sizeof c);
    c.name = "t.gltf";
    c.memory_limit = 1u << 30;
    return c;
}

static geo_gltf_accessor accessor(uint32_t type, uint32_t components, uint64_t count, const void *data,
                                  uint64_t size)
{
    geo_gltf_accessor a;
    memset(&a, 0, sizeof a);
    a.component_type = type;
    a.components = components;
    a.count = count;
    a.data.data = data;
    a.data.size = size;
    return a;
}

static void test_component_types(void **state)
{
    (void)state;
    geo_gltf_ctx c = test_ctx();
    float out[8];
    const int8_t sb[] = {-128, -127, 0, 127};
    geo_gltf_accessor a = accessor(GEO_GLTF_BYTE, 1, 4, sb, sizeof sb);
    assert_geo_ok(geo_gltf_accessor_floats(&c, &a, "a", out));
    assert_true(out[0] == -128 && out[1] == -127 && out[3] == 127);
    a.normalized = true; /* glTF §3.11: max(c / 127, -1) */
    assert_geo_ok(geo_gltf_accessor_floats(&c, &a, "a", out));
    assert_true(out[0] == -1.0f && out[1] == -1.0f && out[2] == 0.0f && out[3] == 1.0f);
    const uint8_t ub[] = {0, 51, 255};
    a = accessor(GEO_GLTF_UNSIGNED_BYTE, 1, 3, ub, sizeof ub);
    a.normalized = true;
    assert_geo_ok(geo_gltf_accessor_floats(&c, &a, "a", out));
    assert_true(out[0] == 0.0f && fabsf(out[1] - 0.2f) < 1e-7f && out[2] == 1.0f);
    const unsigned char ss[] = {0x00, 0x80, 0xff, 0x7f}; /* -32768, 32767 little-endian */
    a = accessor(GEO_GLTF_SHORT, 2, 1, ss, sizeof ss);
    assert_geo_ok(geo_gltf_accessor_floats(&c, &a, "a", out));
    assert_true(out[0] == -32768.0f && out[1] == 32767.0f);
    a.normalized = true;
    assert_geo_ok(geo_gltf_accessor_floats(&c, &a, "a", out));
    assert_true(out[0] == -1.0f && out[1] == 1.0f);
    const unsigned char us[] = {0xff, 0xff, 0x00, 0x00};
    a = accessor(GEO_GLTF_UNSIGNED_SHORT, 2, 1, us, sizeof us);
    a.normalized = true;
    assert_geo_ok(geo_gltf_accessor_floats(&c, &a, "a", out));
    assert_true(out[0] == 1.0f && out[1] == 0.0f);
    const unsigned char ui[] = {0x01, 0x00, 0x01, 0x00};
    a = accessor(GEO_GLTF_UNSIGNED_INT, 1, 1, ui, sizeof ui);
    uint32_t idx[2];
    assert_geo_ok(geo_gltf_accessor_uints(&c, &a, "a", idx));
    assert_int_equal(idx[0], 65537);
    const float fl[] = {1.5f, -0.0f, 3.25e-41f}; /* a subnormal stays bit-exact */
    a = accessor(GEO_GLTF_FLOAT, 3, 1, fl, sizeof fl);
    assert_geo_ok(geo_gltf_accessor_floats(&c, &a, "a", out));
    assert_memory_equal(out, fl, sizeof fl);
    /* normalized float and unsigned int are not glTF */
    a.normalized = true;
    assert_int_equal(geo_gltf_accessor_floats(&c, &a, "accessors[3]", out), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "t.gltf: accessors[3]: normalized float"));
    a = accessor(9999, 1, 1, fl, sizeof fl);
    assert_int_equal(geo_gltf_accessor_floats(&c, &a, "a", out), GEO_ERR_INVALID_DATA);
    /* indices must be unsigned */
    a = accessor(GEO_GLTF_SHORT, 1, 1, ss, sizeof ss);
    assert_int_equal(geo_gltf_accessor_uints(&c, &a, "a", idx), GEO_ERR_INVALID_DATA);
}

static void test_stride_and_bounds(void **state)
{
    (void)state;
    geo_gltf_ctx c = test_ctx();
    /* two VEC2 unsigned-byte elements 4 bytes apart, interleaved with junk */
    const uint8_t data[] = {10, 20, 99, 99, 30, 40};
    geo_gltf_accessor a = accessor(GEO_GLTF_UNSIGNED_BYTE, 2, 2, data, sizeof data);
    a.stride = 4;
    float out[4];
    assert_geo_ok(geo_gltf_accessor_floats(&c, &a, "a", out));
    assert_true(out[0] == 10 && out[1] == 20 && out[2] == 30 && out[3] == 40);
    /* one element more than the view holds */
    a.count = 3;
    assert_int_equal(geo_gltf_accessor_check(&c, &a, "accessors[0]"), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "accessors[0]"));
    /* the last element's end one byte past the view */
    a = accessor(GEO_GLTF_UNSIGNED_BYTE, 2, 2, data, 5);
    a.stride = 4;
    assert_int_equal(geo_gltf_accessor_check(&c, &a, "a"), GEO_ERR_INVALID_DATA);
    /* a stride smaller than the element, or not a multiple of the component */
    a = accessor(GEO_GLTF_FLOAT, 3, 1, data, sizeof data);
    a.stride = 8;
    assert_int_equal(geo_gltf_accessor_check(&c, &a, "a"), GEO_ERR_INVALID_DATA);
    a = accessor(GEO_GLTF_UNSIGNED_SHORT, 1, 1, data, sizeof data);
    a.stride = 5;
    assert_int_equal(geo_gltf_accessor_check(&c, &a, "a"), GEO_ERR_INVALID_DATA);
    /* counts whose byte size overflows 64 bits are refused, not wrapped */
    a = accessor(GEO_GLTF_FLOAT, 4, UINT64_C(1) << 62, data, sizeof data);
    assert_int_equal(geo_gltf_accessor_check(&c, &a, "a"), GEO_ERR_INVALID_DATA);
    a.stride = 252;
    assert_int_equal(geo_gltf_accessor_check(&c, &a, "a"), GEO_ERR_INVALID_DATA);
    /* without a buffer view, the count is held to the memory limit */
    a = accessor(GEO_GLTF_FLOAT, 3, UINT64_C(1) << 40, NULL, 0);
    assert_int_equal(geo_gltf_accessor_check(&c, &a, "a"), GEO_ERR_LIMIT);
    a = accessor(GEO_GLTF_FLOAT, 3, 0, data, sizeof data);
    assert_int_equal(geo_gltf_accessor_check(&c, &a, "a"), GEO_ERR_INVALID_DATA);
}

static void test_sparse(void **state)
{
    (void)state;
    geo_gltf_ctx c = test_ctx();
    const float base[] = {1, 2, 3, 4, 5};
    const uint16_t where[] = {1, 4};
    const float values[] = {20, 50};
    geo_gltf_accessor a = accessor(GEO_GLTF_FLOAT, 1, 5, base, sizeof base);
    a.sparse_count = 2;
    a.sparse_index_type = GEO_GLTF_UNSIGNED_SHORT;
    a.sparse_indices.data = (const unsigned char *)where;
    a.sparse_indices.size = sizeof where;
    a.sparse_values.data = (const unsigned char *)values;
    a.sparse_values.size = sizeof values;
    float out[5];
    assert_geo_ok(geo_gltf_accessor_floats(&c, &a, "a", out));
    const float expected[] = {1, 20, 3, 4, 50};
    assert_memory_equal(out, expected, sizeof out);
    /* without a buffer view the base is zeros */
    a.data.data = NULL;
    a.data.size = 0;
    assert_geo_ok(geo_gltf_accessor_floats(&c, &a, "a", out));
    assert_true(out[0] == 0 && out[1] == 20 && out[4] == 50);
    /* a sparse index past the count */
    const uint16_t bad[] = {1, 5};
    a.sparse_indices.data = (const unsigned char *)bad;
    assert_int_equal(geo_gltf_accessor_floats(&c, &a, "accessors[2]", out), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "accessors[2]: sparse.indices[1] = 5"));
    /* sparse values beyond their view */
    a.sparse_indices.data = (const unsigned char *)where;
    a.sparse_values.size = 4;
    assert_int_equal(geo_gltf_accessor_check(&c, &a, "a"), GEO_ERR_INVALID_DATA);
    /* more sparse entries than elements */
    a.sparse_values.size = sizeof values;
    a.sparse_count = 6;
    assert_int_equal(geo_gltf_accessor_check(&c, &a, "a"), GEO_ERR_INVALID_DATA);
}
#endif

/* ---- whole files ---------------------------------------------------------- */

static void base64(const void *data, size_t size, char *out)
{
    static const char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const unsigned char *p = data;
    size_t o = 0;
    for (size_t i = 0; i < size; i += 3) {
        uint32_t v = (uint32_t)p[i] << 16 | (i + 1 < size ? (uint32_t)p[i + 1] << 8 : 0) |
                     (i + 2 < size ? p[i + 2] : 0);
        out[o++] = alphabet[v >> 18 & 63];
        out[o++] = alphabet[v >> 12 & 63];
        out[o++] = i + 1 < size ? alphabet[v >> 6 & 63] : '=';
        out[o++] = i + 2 < size ? alphabet[v & 63] : '=';
    }
    out[o] = '\0';
}

/* A buffer of 4 positions (a unit quad in z = 0), 4 normals (+z) and the
 * indices 0 1 2 3 as unsigned shorts; `rest` is spliced into the JSON after
 * the buffer, accessors and views. Accessors: 0 POSITION, 1 NORMAL, 2
 * indices (count 3), 3 indices (count 4). */
static char *quad_gltf(const char *rest)
{
    struct {
        float pos[12];
        float nrm[12];
        uint16_t idx[4];
    } data = {{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1}, {0, 1, 2, 3}};
    char b64[512];
    base64(&data, sizeof data, b64);
    char *text = malloc(8192);
    assert_non_null(text);
    snprintf(text, 8192,
             "{\"asset\":{\"version\":\"2.0\"},"
             "\"buffers\":[{\"byteLength\":%zu,\"uri\":\"data:application/octet-stream;base64,%s\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteLength\":48},{\"buffer\":0,\"byteOffset\":48,\"byteLength\":48},"
             "{\"buffer\":0,\"byteOffset\":96,\"byteLength\":8}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},"
             "{\"bufferView\":1,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},"
             "{\"bufferView\":2,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"},"
             "{\"bufferView\":2,\"componentType\":5123,\"count\":4,\"type\":\"SCALAR\"}]%s}",
             sizeof data, b64, rest);
    return text;
}

static geo_status read_text(const char *text, geo_scene **scene)
{
    return geo_scene_read_memory(text, strlen(text), "t.gltf", NULL, scene, NULL);
}

static geo_status read_quad(const char *rest, geo_scene **scene)
{
    char *text = quad_gltf(rest);
    geo_status s = read_text(text, scene);
    free(text);
    return s;
}

static geo_status flatten_quad(const char *rest, geo_mesh **mesh)
{
    char *text = quad_gltf(rest);
    geo_read_options o = geo_read_options_default();
    o.format = GEO_FORMAT_GLTF;
    geo_status s = geo_mesh_read_memory(text, strlen(text), "t.gltf", &o, mesh, NULL);
    free(text);
    return s;
}

#define SKIP_WITHOUT_GLTF()                                                                          \
    do {                                                                                             \
        geo_scene *probe_;                                                                           \
        if (geo_scene_read_memory("{}", 2, "probe.gltf", NULL, &probe_, NULL) == GEO_ERR_UNSUPPORTED && \
            strstr(geo_last_error(), "GEO_WITH_GLTF")) {                                             \
            print_message("built without GEO_WITH_GLTF: skipped\n");                                \
            skip();                                                                                  \
        }                                                                                            \
        geo_scene_destroy(probe_);                                                                   \
    } while (0)

static void test_modes(void **state)
{
    (void)state;
    SKIP_WITHOUT_GLTF();
    static const struct {
        int mode;
        int indices; /* accessor, -1: none */
        uint32_t faces, lines, points;
    } cases[] = {
        {4, 2, 1, 0, 0},  /* triangles, 3 indices */
        {4, -1, 1, 0, 0}, /* non-indexed: 4 vertices, one whole triangle */
        {5, 3, 2, 0, 0},  /* strip of 4 */
        {6, 3, 2, 0, 0},  /* fan of 4 */
        {0, 3, 0, 0, 4},  /* points */
        {1, 3, 0, 2, 0},  /* lines */
        {3, 3, 0, 1, 0},  /* line strip */
        {2, 3, 0, 1, 0},  /* line loop */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char rest[512], ind[32] = "";
        if (cases[i].indices >= 0)
            snprintf(ind, sizeof ind, ",\"indices\":%d", cases[i].indices);
        snprintf(rest, sizeof rest,
                 ",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1},\"mode\":%d%s}]}]",
                 cases[i].mode, ind);
        geo_scene *scene;
        assert_geo_ok(read_quad(rest, &scene));
        geo_mesh *m = scene->meshes[0].primitives[0].mesh;
        assert_int_equal(scene->meshes[0].primitives[0].mode, cases[i].mode);
        assert_int_equal(m->vertex_count, 4);
        assert_int_equal(m->face_count, cases[i].faces);
        assert_int_equal(m->line_count, cases[i].lines);
        assert_int_equal(m->point_count, cases[i].points);
        if (cases[i].mode == 5) {
            /* the second strip triangle keeps the first one's winding */
            const uint32_t *t = geo_mesh_face(m, 1);
            assert_true(t[0] == 1 && t[1] == 3 && t[2] == 2);
        }
        if (cases[i].mode == 2)
            assert_int_equal(m->line_offsets[1], 5);
        geo_scene_destroy(scene);
    }
}

static void test_transforms_and_scenes(void **state)
{
    (void)state;
    SKIP_WITHOUT_GLTF();
    /* scene 1 (the default) instances the quad twice: translated by +10 x,
     * and under a parent scaling x by 2 with a child rotating 90° about x */
    const char *rest = ",\"meshes\":[{\"name\":\"quad\",\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":1},"
                       "\"indices\":3,\"mode\":6}]}],"
                       "\"nodes\":[{\"mesh\":0,\"translation\":[10,0,0]},{\"scale\":[2,1,1],\"children\":[2]},"
                       "{\"mesh\":0,\"rotation\":[0.70710678,0,0,0.70710678]},{\"mesh\":0,\"name\":\"unused\"}],"
                       "\"scenes\":[{\"nodes\":[3]},{\"nodes\":[0,1]}],\"scene\":1";
    geo_mesh *m;
    assert_geo_ok(flatten_quad(rest, &m));
    assert_int_equal(m->vertex_count, 8);
    assert_int_equal(m->face_count, 4);
    assert_true(m->positions[3] == 11.0f); /* vertex 1 of the translated instance */
    /* second instance, vertex 2 (1, 1, 0): rotated to (1, 0, 1), scaled to (2, 0, 1) */
    assert_true(fabsf(m->positions[18] - 2.0f) < 1e-6f && fabsf(m->positions[19]) < 1e-6f &&
                fabsf(m->positions[20] - 1.0f) < 1e-6f);
    /* normals (0, 0, 1) rotate to (0, -1, 0); the x scale leaves them unit */
    assert_true(fabsf(m->normals[13] + 1.0f) < 1e-6f && fabsf(m->normals[14]) < 1e-6f);
    geo_mesh_destroy(m);

    /* the inverse transpose: a shear-free non-uniform scale tilts a slanted normal */
    geo_scene *scene;
    assert_geo_ok(read_quad(rest, &scene));
    assert_int_equal(scene->scene_count, 2);
    assert_int_equal(scene->default_scene, 1);
    assert_string_equal(scene->meshes[0].name, "quad");
    scene->nodes[0].translation[0] = 0;
    scene->nodes[0].scale[0] = 2; /* x doubled: a normal (1, 0, 1) becomes (0.5, 0, 1) normalised */
    float *n = scene->meshes[0].primitives[0].mesh->normals;
    n[0] = n[2] = 0.70710678f;
    n[1] = 0;
    scene->scenes[1].node_count = 1;
    assert_geo_ok(geo_scene_flatten(scene, GEO_SCENE_NONE, &m));
    float len = sqrtf(0.25f + 1.0f);
    assert_true(fabsf(m->normals[0] - 0.5f / len) < 1e-6f && fabsf(m->normals[2] - 1.0f / len) < 1e-6f);
    geo_mesh_destroy(m);
    assert_geo_ok(geo_scene_flatten(scene, 0, &m)); /* scene 0: the unused node alone */
    assert_int_equal(m->vertex_count, 4);
    assert_int_equal(m->group_count, 1);
    assert_string_equal(m->groups[0].name, "unused");
    geo_mesh_destroy(m);
    assert_int_equal(geo_scene_flatten(scene, 2, &m), GEO_ERR_INVALID_ARGUMENT);

    /* a NaN matrix (only the API can make one: JSON has no NaN) */
    scene->nodes[3].has_matrix = true;
    scene->nodes[3].matrix[5] = NAN;
    assert_int_equal(geo_scene_flatten(scene, 0, &m), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "nodes[3]"));
    geo_scene_destroy(scene);

    /* matrices whose product leaves the float range */
    const char *huge = ",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
                       "\"nodes\":[{\"scale\":[1e30,1,1],\"children\":[1]},{\"mesh\":0,\"scale\":[1e30,1,1]}],"
                       "\"scenes\":[{\"nodes\":[0]}]";
    assert_int_equal(flatten_quad(huge, &m), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "t.gltf: nodes[1]"));
}

static void test_materials(void **state)
{
    (void)state;
    SKIP_WITHOUT_GLTF();
    const char *rest =
        ",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":2,\"material\":0}]}],"
        "\"images\":[{\"uri\":\"tex%20ture.png\"},{\"bufferView\":2,\"mimeType\":\"image/png\"},"
        "{\"uri\":\"data:image/png;base64,iVBORw==\"}],"
        "\"samplers\":[{\"magFilter\":9729,\"wrapS\":33071}],"
        "\"textures\":[{\"source\":0,\"sampler\":0},{\"source\":1}],"
        "\"materials\":[{\"name\":\"red\",\"pbrMetallicRoughness\":{\"baseColorFactor\":[1,0,0,0.5],"
        "\"baseColorTexture\":{\"index\":0,\"extensions\":{\"KHR_texture_transform\":{\"offset\":[0.5,0],"
        "\"scale\":[2,2]}}},\"metallicFactor\":0.25,\"roughnessFactor\":0.75,"
        "\"metallicRoughnessTexture\":{\"index\":1,\"texCoord\":1}},"
        "\"normalTexture\":{\"index\":1,\"scale\":0.5},\"occlusionTexture\":{\"index\":1,\"strength\":0.3},"
        "\"emissiveFactor\":[0,1,0],\"alphaMode\":\"MASK\",\"alphaCutoff\":0.4,\"doubleSided\":true,"
        "\"extensions\":{\"KHR_materials_unlit\":{}}}],"
        "\"extensionsUsed\":[\"KHR_materials_unlit\",\"KHR_texture_transform\",\"EXT_unknown\"],"
        "\"extensionsRequired\":[\"KHR_texture_transform\"]";
    geo_scene *scene;
    assert_geo_ok(read_quad(rest, &scene));
    assert_int_equal(scene->material_count, 1);
    const geo_scene_material *mt = &scene->materials[0];
    assert_string_equal(mt->name, "red");
    assert_true(mt->base_color[0] == 1 && mt->base_color[3] == 0.5f);
    assert_int_equal(mt->base_color_texture.texture, 0);
    assert_true(mt->base_color_texture.has_transform && mt->base_color_texture.offset[0] == 0.5f &&
                mt->base_color_texture.uv_scale[1] == 2);
    assert_true(mt->metallic == 0.25f && mt->roughness == 0.75f);
    assert_int_equal(mt->metallic_roughness_texture.texcoord, 1);
    assert_true(mt->normal_texture.scale == 0.5f && fabsf(mt->occlusion_texture.scale - 0.3f) < 1e-7f);
    assert_true(mt->emissive[1] == 1 && mt->alpha_mode == GEO_ALPHA_MASK && fabsf(mt->alpha_cutoff - 0.4f) < 1e-7f);
    assert_true(mt->double_sided && mt->unlit);
    assert_int_equal(mt->emissive_texture.texture, GEO_SCENE_NONE);
    assert_int_equal(scene->sampler_count, 1);
    assert_int_equal(scene->samplers[0].mag_filter, 9729);
    assert_int_equal(scene->samplers[0].wrap_s, 33071);
    assert_int_equal(scene->samplers[0].wrap_t, 10497);
    assert_int_equal(scene->textures[1].sampler, GEO_SCENE_NONE);
    assert_string_equal(scene->images[0].uri, "tex%20ture.png"); /* as written, never resolved here */
    /* a buffer view's bytes verbatim: the 4 indices of the quad buffer */
    assert_int_equal(scene->images[1].size, 8);
    const uint16_t idx[4] = {0, 1, 2, 3};
    assert_memory_equal(scene->images[1].data, idx, 8);
    assert_string_equal(scene->images[1].mime_type, "image/png");
    assert_int_equal(scene->images[2].size, 4);
    assert_memory_equal(scene->images[2].data, "\x89PNG", 4);
    assert_int_equal(scene->extensions_used_count, 3);
    assert_int_equal(scene->extensions_required_count, 1);
    geo_scene_destroy(scene);

    /* flattened, the material becomes the mesh's, on every face of the primitive */
    geo_mesh *m;
    assert_geo_ok(flatten_quad(rest, &m));
    assert_int_equal(m->material_count, 1);
    assert_string_equal(m->materials[0].name, "red");
    assert_true(m->materials[0].diffuse[0] == 1 && m->materials[0].opacity == 0.5f);
    assert_string_equal(m->materials[0].map_diffuse, "tex%20ture.png");
    assert_non_null(m->face_materials);
    assert_int_equal(m->face_materials[0], 0);
    geo_mesh_destroy(m);
}

static void test_quantized(void **state)
{
    (void)state;
    SKIP_WITHOUT_GLTF();
    /* KHR_mesh_quantization: positions as (non-normalized) shorts, uvs as
     * normalized unsigned bytes, interleaved with a stride of 8 */
    struct {
        int16_t p[3];
        uint8_t uv[2];
    } v[3] = {{{0, 0, 0}, {0, 0}}, {{100, 0, 0}, {255, 0}}, {{0, -100, 0}, {0, 255}}};
    char b64[128];
    base64(v, sizeof v, b64);
    char text[2048];
    snprintf(text, sizeof text,
             "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"KHR_mesh_quantization\"],"
             "\"extensionsRequired\":[\"KHR_mesh_quantization\"],"
             "\"buffers\":[{\"byteLength\":24,\"uri\":\"data:application/gltf-buffer;base64,%s\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteLength\":24,\"byteStride\":8}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5122,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":0,\"byteOffset\":6,\"componentType\":5121,\"normalized\":true,\"count\":3,"
             "\"type\":\"VEC2\"}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"TEXCOORD_0\":1}}]}]}",
             b64);
    geo_scene *scene;
    assert_geo_ok(read_text(text, &scene));
    const geo_mesh *m = scene->meshes[0].primitives[0].mesh;
    assert_true(m->positions[3] == 100 && m->positions[7] == -100);
    assert_true(m->uvs[2] == 1.0f && m->uvs[5] == 1.0f && m->uvs[4] == 0.0f);
    assert_int_equal(m->face_count, 1);
    geo_scene_destroy(scene);
}

/* Each malformed file fails with `status` and a message containing `needle`. */
static void expect_failure(const char *text, size_t size, geo_status status, const char *needle)
{
    geo_scene *scene = (geo_scene *)1;
    geo_status s = geo_scene_read_memory(text, size, "t.gltf", NULL, &scene, NULL);
    if (s != status || !strstr(geo_last_error(), needle))
        fail_msg("expected %s with \"%s\", got %s: %s", geo_status_name(status), needle, geo_status_name(s),
                 geo_last_error());
    assert_null(scene);
}

static void expect_quad_failure(const char *rest, geo_status status, const char *needle)
{
    char *text = quad_gltf(rest);
    expect_failure(text, strlen(text), status, needle);
    free(text);
}

static void test_bad_json_and_schema(void **state)
{
    (void)state;
    SKIP_WITHOUT_GLTF();
    const char *broken = "{\"asset\":{\"version\":\"2.0\"},\n  \"nodes\": [ {, ]\n}";
    expect_failure(broken, strlen(broken), GEO_ERR_INVALID_DATA, "t.gltf:2:");
    expect_failure("[]", 2, GEO_ERR_INVALID_DATA, "not an object");
    expect_failure("{}", 2, GEO_ERR_INVALID_DATA, "asset: missing");
    const char *v1 = "{\"asset\":{\"version\":\"1.0\"}}";
    expect_failure(v1, strlen(v1), GEO_ERR_UNSUPPORTED, "glTF 1.0");
    const char *req = "{\"asset\":{\"version\":\"2.0\"},\"extensionsRequired\":[\"KHR_materials_variants\"]}";
    expect_failure(req, strlen(req), GEO_ERR_UNSUPPORTED, "extension KHR_materials_variants is not supported");
    expect_quad_failure(",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":\"0\"}}]}]",
                        GEO_ERR_INVALID_DATA, "meshes[0].primitives[0].attributes.POSITION: expected an index");
    expect_quad_failure(",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"mode\":7}]}]",
                        GEO_ERR_INVALID_DATA, "meshes[0].primitives[0].mode: 7 out of range");
    expect_quad_failure(",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0,\"NORMAL\":2}}]}]",
                        GEO_ERR_INVALID_DATA, "NORMAL: accessor 2 has 1 components");
    expect_quad_failure(",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":9}}]}]", GEO_ERR_INVALID_DATA,
                        "POSITION: accessor 9 out of range (4 accessors)");
    const char *dup = "{\"asset\":{\"version\":\"2.0\"},\"asset\":{\"version\":\"2.0\"}}";
    expect_failure(dup, strlen(dup), GEO_ERR_INVALID_DATA, "duplicate");
}

static void test_bad_data(void **state)
{
    (void)state;
    SKIP_WITHOUT_GLTF();
    /* index out of range, with the JSON path the issue asks for */
    struct {
        float p[9];
        uint16_t i[3];
    } tri = {{0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 4097}};
    char b64[128], text[2048];
    base64(&tri, sizeof tri, b64);
    snprintf(text, sizeof text,
             "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":42,\"uri\":\"data:;base64,%s\"}],"
             "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":6}],"
             "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
             "{\"bufferView\":1,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"}],"
             "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}]}",
             b64);
    expect_failure(text, strlen(text), GEO_ERR_INVALID_DATA,
                   "t.gltf: meshes[0].primitives[0].indices: index 4097 out of range (3 vertices)");
    /* accessor beyond its buffer view */
    expect_quad_failure(",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":4}]}],"
                        "\"x\":0",
                        GEO_ERR_INVALID_DATA, "accessor 4 out of range");
    char *q = quad_gltf("");
    char *at = strstr(q, "\"count\":3");
    memcpy(at, "\"count\":5", 9); /* 5 shorts in a view of 8 bytes */
    char *end = q + strlen(q) - 1;
    strcpy(end, ",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":2}]}]}");
    expect_failure(q, strlen(q), GEO_ERR_INVALID_DATA, "accessors[2]: data: 5 elements of 2 bytes");
    free(q);
    /* a count whose byte size overflows */
    q = quad_gltf("");
    at = strstr(q, "\"count\":4");
    char *text2 = malloc(strlen(q) + 256);
    assert_non_null(text2);
    size_t head = (size_t)(at - q);
    memcpy(text2, q, head);
    strcpy(text2 + head, "\"count\":4611686018427387904");
    strcat(text2, at + strlen("\"count\":4"));
    text2[strlen(text2) - 1] = '\0';
    strcat(text2, ",\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}]}");
    expect_failure(text2, strlen(text2), GEO_ERR_INVALID_DATA, "accessors[0]");
    free(text2);
    free(q);
    /* a buffer view beyond its buffer, a byteLength beyond the data */
    const char *views = "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":3,\"uri\":\"data:;base64,AAAA\"}],"
                        "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":2,\"byteLength\":2}]}";
    expect_failure(views, strlen(views), GEO_ERR_INVALID_DATA, "bufferViews[0]: bytes 2 to 4 beyond buffer 0");
    const char *len = "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":4,\"uri\":\"data:;base64,AAAA\"}]}";
    expect_failure(len, strlen(len), GEO_ERR_INVALID_DATA, "buffers[0]: byteLength 4, but the data holds 3 bytes");
    /* bad base64 */
    const char *b = "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":3,\"uri\":\"data:;base64,AA*A\"}]}";
    expect_failure(b, strlen(b), GEO_ERR_INVALID_DATA, "buffers[0].uri: bad base64: character 2");
    const char *b2 = "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":1,\"uri\":\"data:;base64,AAAAA\"}]}";
    expect_failure(b2, strlen(b2), GEO_ERR_INVALID_DATA, "bad base64");
    /* cyclic and shared nodes */
    expect_quad_failure(",\"nodes\":[{\"children\":[1]},{\"children\":[0]}]", GEO_ERR_INVALID_DATA, "cycle");
    expect_quad_failure(",\"nodes\":[{\"children\":[0]}]", GEO_ERR_INVALID_DATA, "its own child");
    expect_quad_failure(",\"nodes\":[{\"children\":[2]},{\"children\":[2]},{}]", GEO_ERR_INVALID_DATA,
                        "nodes[1].children[0]: node 2 already has parent 0");
    /* a matrix entry beyond the float range (JSON has no NaN) */
    expect_quad_failure(",\"nodes\":[{\"matrix\":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1e39]}]", GEO_ERR_INVALID_DATA,
                        "nodes[0].matrix: element 15");
    /* a missing external buffer is an I/O error naming the file */
    const char *ext = "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":4,\"uri\":\"no%20such.bin\"}]}";
    geo_scene *scene;
    char name[512];
    test_tmp_path("gltf_missing/x.gltf", name, sizeof name);
    assert_int_equal(geo_scene_read_memory(ext, strlen(ext), name, NULL, &scene, NULL), GEO_ERR_IO);
    assert_non_null(strstr(geo_last_error(), "gltf_missing/no such.bin"));
}

static void put32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)v, p[1] = (unsigned char)(v >> 8), p[2] = (unsigned char)(v >> 16),
    p[3] = (unsigned char)(v >> 24);
}

static void test_glb(void **state)
{
    (void)state;
    SKIP_WITHOUT_GLTF();
    /* a GLB of one triangle: JSON chunk, then a BIN chunk of 3 positions */
    const char *json = "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":36}],"
                       "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],"
                       "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
                       "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
                       "\"nodes\":[{\"mesh\":0}],\"scenes\":[{\"nodes\":[0]}]}";
    size_t jl = (strlen(json) + 3) & ~(size_t)3;
    size_t total = 12 + 8 + jl + 8 + 36;
    unsigned char *glb = calloc(1, total);
    assert_non_null(glb);
    memcpy(glb, "glTF", 4);
    put32(glb + 4, 2);
    put32(glb + 8, (uint32_t)total);
    put32(glb + 12, (uint32_t)jl);
    memcpy(glb + 16, "JSON", 4);
    memset(glb + 20, ' ', jl);
    memcpy(glb + 20, json, strlen(json));
    put32(glb + 20 + jl, 36);
    memcpy(glb + 24 + jl, "BIN\0", 4);
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    memcpy(glb + 28 + jl, p, 36);
    geo_read_options o = geo_read_options_default();
    o.format = GEO_FORMAT_GLB;
    geo_mesh *m;
    test_tracking tracking;
    geo_allocator a = test_tracking_allocator(&tracking);
    o.allocator = &a;
    assert_geo_ok(geo_mesh_read_memory(glb, total, "t.glb", &o, &m, NULL));
    assert_int_equal(m->face_count, 1);
    assert_true(m->positions[3] == 1.0f);
    geo_mesh_destroy(m);
    assert_int_equal(tracking.live_bytes, 0);
    assert_int_equal(tracking.mismatches, 0);
    geo_scene *scene;
    /* truncated: every prefix fails cleanly */
    for (size_t n = 0; n < total; n += n < 40 ? 1 : 17) {
        geo_status s = geo_scene_read_memory(glb, n, "t.glb", &o, &scene, NULL);
        assert_int_not_equal(s, GEO_OK);
        assert_non_null(strstr(geo_last_error(), "t.glb"));
    }
    assert_int_equal(geo_scene_read_memory(glb, 8, "t.glb", &o, &scene, NULL), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "truncated GLB"));
    /* a chunk longer than the file */
    put32(glb + 20 + jl, 1000);
    assert_int_equal(geo_scene_read_memory(glb, total, "t.glb", &o, &scene, NULL), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "GLB chunk 1 declares 1000 bytes"));
    put32(glb + 20 + jl, 36);
    put32(glb + 12, 0xfffffff0u);
    assert_int_equal(geo_scene_read_memory(glb, total, "t.glb", &o, &scene, NULL), GEO_ERR_INVALID_DATA);
    put32(glb + 12, (uint32_t)jl);
    /* a header length beyond the file */
    put32(glb + 8, (uint32_t)total + 1);
    assert_int_equal(geo_scene_read_memory(glb, total, "t.glb", &o, &scene, NULL), GEO_ERR_INVALID_DATA);
    put32(glb + 8, (uint32_t)total);
    /* a buffer larger than the BIN chunk */
    char *big = strstr((char *)glb + 20, "\"byteLength\":36");
    memcpy(big, "\"byteLength\":37", 15);
    assert_int_equal(geo_scene_read_memory(glb, total, "t.glb", &o, &scene, NULL), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "buffers[0]: byteLength 37"));
    assert_int_equal(tracking.live_bytes, 0);
    free(glb);
}

/* KHR_draco_mesh_compression: a Draco bitstream in a buffer view, the
 * accessors without data; a corrupt bitstream fails naming the primitive. */
static void test_draco(void **state)
{
    (void)state;
    SKIP_WITHOUT_GLTF();
#ifndef GEO_HAVE_DRACO
    print_message("built without GEO_WITH_DRACO: skipped\n");
    skip();
#else
    geo_mesh *quad;
    assert_geo_ok(geo_mesh_create(NULL, &quad));
    const float p[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    for (int i = 0; i < 4; i++)
        assert_geo_ok(geo_mesh_add_vertex(quad, p[3 * i], p[3 * i + 1], p[3 * i + 2], NULL));
    const uint32_t tris[6] = {0, 1, 2, 0, 2, 3};
    assert_geo_ok(geo_mesh_add_faces(quad, tris, 2, 3));
    void *data;
    size_t size;
    assert_geo_ok(geo_draco_encode(quad, NULL, &data, &size, NULL));
    geo_mesh_destroy(quad);
    char *b64 = malloc(size * 2 + 8), *text = malloc(size * 2 + 2048);
    assert_non_null(b64);
    assert_non_null(text);
    for (int corrupt = 0; corrupt < 2; corrupt++) {
        if (corrupt)
            memset((unsigned char *)data + size / 2, 0xff, size - size / 2);
        base64(data, size, b64);
        sprintf(text,
                "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"KHR_draco_mesh_compression\"],"
                "\"extensionsRequired\":[\"KHR_draco_mesh_compression\"],"
                "\"buffers\":[{\"byteLength\":%zu,\"uri\":\"data:;base64,%s\"}],"
                "\"bufferViews\":[{\"buffer\":0,\"byteLength\":%zu}],"
                "\"accessors\":[{\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},"
                "{\"componentType\":5125,\"count\":6,\"type\":\"SCALAR\"}],"
                "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,"
                "\"extensions\":{\"KHR_draco_mesh_compression\":{\"bufferView\":0,\"attributes\":{\"POSITION\":0}}}}]}]}",
                size, b64, size);
        geo_scene *scene;
        geo_status s = read_text(text, &scene);
        if (corrupt) {
            assert_int_not_equal(s, GEO_OK);
            assert_non_null(strstr(geo_last_error(), "t.gltf: meshes[0].primitives[0].extensions.KHR_draco_mesh_compression"));
            continue;
        }
        assert_geo_ok(s);
        const geo_mesh *m = scene->meshes[0].primitives[0].mesh;
        assert_int_equal(m->vertex_count, 4);
        assert_int_equal(m->face_count, 2);
        geo_bounds b;
        geo_mesh_bounds(m, &b);
        assert_true(fabsf(b.max[0] - 1) < 1e-3f && fabsf(b.max[1] - 1) < 1e-3f && fabsf(b.min[0]) < 1e-3f);
        geo_scene_destroy(scene);
    }
    free(b64);
    free(text);
    geo_draco_free(data);
#endif
}

/* EXT_meshopt_compression: a view whose compressed bytes are malformed, or
 * whose declared size is not the view's, fails naming the view. */
static void test_meshopt(void **state)
{
    (void)state;
    SKIP_WITHOUT_GLTF();
    const char *ext = "{\"asset\":{\"version\":\"2.0\"},\"extensionsRequired\":[\"EXT_meshopt_compression\"]}";
    geo_scene *scene;
    if (read_text(ext, &scene) == GEO_ERR_UNSUPPORTED) {
        print_message("built without meshoptimizer: skipped\n");
        skip();
    }
    geo_scene_destroy(scene);
    const char *head = "{\"asset\":{\"version\":\"2.0\"},\"extensionsUsed\":[\"EXT_meshopt_compression\"],"
                       "\"buffers\":[{\"byteLength\":12,\"uri\":\"data:;base64,oAAAAAAAAAAAAAAA\"},"
                       "{\"byteLength\":48,\"extensions\":{\"EXT_meshopt_compression\":{\"fallback\":true}}}],"
                       "\"bufferViews\":[{\"buffer\":1,\"byteLength\":%d,\"extensions\":{\"EXT_meshopt_compression\":"
                       "{\"buffer\":0,\"byteLength\":12,\"byteStride\":12,\"count\":4,\"mode\":\"%s\"}}}]}";
    char text[1024];
    snprintf(text, sizeof text, head, 48, "ATTRIBUTES");
    expect_failure(text, strlen(text), GEO_ERR_INVALID_DATA,
                   "bufferViews[0].extensions.EXT_meshopt_compression: malformed ATTRIBUTES data");
    snprintf(text, sizeof text, head, 40, "ATTRIBUTES");
    expect_failure(text, strlen(text), GEO_ERR_INVALID_DATA, "count 4 x byteStride 12 is not the view's byteLength 40");
    snprintf(text, sizeof text, head, 48, "TRIANGLES");
    expect_failure(text, strlen(text), GEO_ERR_INVALID_DATA, "byteStride 12 for mode TRIANGLES");
    /* a plain view on the fallback buffer has no data */
    const char *plain = "{\"asset\":{\"version\":\"2.0\"},"
                        "\"buffers\":[{\"byteLength\":48,\"extensions\":{\"EXT_meshopt_compression\":{\"fallback\":true}}}],"
                        "\"bufferViews\":[{\"buffer\":0,\"byteLength\":48}]}";
    expect_failure(plain, strlen(plain), GEO_ERR_INVALID_DATA, "bufferViews[0]: refers to buffer 0, a fallback");
}

/* The writer: OBJ with materials and a texture (assimp's spider) to .glb and
 * .gltf (+ .bin) and back keeps positions, (unit) normals and uvs bit-exact, each
 * material's triangles, the material names and the map_Kd reference. */
static void test_write_round_trip(void **state)
{
    (void)state;
    SKIP_WITHOUT_GLTF();
    const char *models = getenv("ASSIMP_MODELS");
    char obj[1024];
    snprintf(obj, sizeof obj, "%s/OBJ/spider.obj", models ? models : "/usr/share/assimp/models");
    geo_mesh *in;
    if (geo_mesh_read(obj, NULL, &in, NULL) != GEO_OK) {
        print_message("%s: %s (Debian package assimp-testmodels): skipped\n", obj, geo_last_error());
        skip();
    }
    assert_true(in->material_count > 1 && in->uvs && in->normals);
    const char *names[] = {"round_trip.glb", "round_trip.gltf"};
    for (int k = 0; k < 2; k++) {
        char path[1024];
        test_tmp_path(names[k], path, sizeof path);
        assert_geo_ok(geo_mesh_write(path, in, NULL));
        geo_mesh *out;
        assert_geo_ok(geo_mesh_read(path, NULL, &out, NULL));
        assert_int_equal(out->vertex_count, in->vertex_count);
        assert_memory_equal(out->positions, in->positions, (size_t)in->vertex_count * 12);
        /* bit-exact but for the spider's zero normals, which glTF's unit
         * normals make +Z */
        for (uint32_t v = 0; v < in->vertex_count; v++) {
            const float *a = in->normals + (size_t)v * 3, *b = out->normals + (size_t)v * 3;
            if (a[0] == 0 && a[1] == 0 && a[2] == 0) {
                assert_true(b[0] == 0 && b[1] == 0 && b[2] == 1);
            } else {
                assert_memory_equal(a, b, 12);
            }
        }
        assert_memory_equal(out->uvs, in->uvs, (size_t)in->vertex_count * 8);
        assert_int_equal(out->face_count, geo_mesh_triangle_count(in));
        assert_int_equal(out->material_count, in->material_count);
        for (uint32_t m = 0; m < in->material_count; m++) {
            assert_string_equal(out->materials[m].name, in->materials[m].name);
            if (in->materials[m].map_diffuse)
                assert_string_equal(out->materials[m].map_diffuse, in->materials[m].map_diffuse);
            assert_true(out->materials[m].diffuse[1] == in->materials[m].diffuse[1]);
            uint64_t a = 0, b = 0;
            for (uint32_t f = 0; f < in->face_count; f++)
                a += in->face_materials[f] == m ? geo_mesh_face_size(in, f) - 2 : 0;
            for (uint32_t f = 0; f < out->face_count; f++)
                b += out->face_materials[f] == m;
            assert_int_equal(a, b);
        }
        geo_mesh_destroy(out);
    }
    geo_mesh_destroy(in);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
#ifdef GEO_HAVE_GLTF
        cmocka_unit_test(test_component_types),
        cmocka_unit_test(test_stride_and_bounds),
        cmocka_unit_test(test_sparse),
#endif
        cmocka_unit_test(test_modes),
        cmocka_unit_test(test_transforms_and_scenes),
        cmocka_unit_test(test_materials),
        cmocka_unit_test(test_quantized),
        cmocka_unit_test(test_bad_json_and_schema),
        cmocka_unit_test(test_bad_data),
        cmocka_unit_test(test_glb),
        cmocka_unit_test(test_draco),
        cmocka_unit_test(test_meshopt),
        cmocka_unit_test(test_write_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
