/* OFF, PLY and STL reading and writing. */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <dirent.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/io.h"

#ifdef GEO_TEST_HAVE_ASSIMP
#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#endif

/* ---- helpers -------------------------------------------------------------- */

static uint64_t splitmix(uint64_t *state)
{
    uint64_t z = (*state += UINT64_C(0x9E3779B97F4A7C15));
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

/* Any finite float, including subnormals, -0 and extremes. */
static float any_float(uint64_t *state)
{
    for (;;) {
        uint32_t bits = (uint32_t)splitmix(state);
        float f;
        memcpy(&f, &bits, 4);
        if (isfinite(f))
            return f;
    }
}

static float unit_float(uint64_t *state)
{
    return (float)(splitmix(state) >> 40) / (float)(1 << 24);
}

/* A mesh with every attribute and faces of 3, 4, 5 and 300 corners. */
static geo_mesh *make_mesh_sized(bool byte_colors, uint32_t n)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    assert_geo_ok(geo_mesh_enable_attributes(m, GEO_ATTR_NORMAL | GEO_ATTR_UV | GEO_ATTR_COLOR));
    assert_geo_ok(geo_mesh_add_vertices(m, n, NULL));
    uint64_t rng = 42;
    for (uint32_t i = 0; i < n * 3; i++) {
        m->positions[i] = any_float(&rng);
        m->normals[i] = any_float(&rng);
    }
    m->positions[0] = -0.0f;
    m->positions[1] = FLT_MAX;
    m->positions[2] = 1e-45f;
    m->positions[3] = 0.1f;
    for (uint32_t i = 0; i < n * 2; i++)
        m->uvs[i] = any_float(&rng);
    for (uint32_t i = 0; i < n * 4; i++)
        m->colors[i] = byte_colors ? (float)(splitmix(&rng) % 256) / 255.0f : unit_float(&rng);
    uint32_t c[300];
    for (uint32_t f = 0; f < 60; f++) {
        uint32_t k = 3 + f % 3;
        for (uint32_t i = 0; i < k; i++)
            c[i] = (uint32_t)(splitmix(&rng) % n);
        assert_geo_ok(geo_mesh_add_face(m, c, k));
    }
    if (n >= 300) {
        for (uint32_t i = 0; i < 300; i++)
            c[i] = i;
        assert_geo_ok(geo_mesh_add_face(m, c, 300));
    }
    return m;
}

static geo_mesh *make_mesh(bool byte_colors)
{
    return make_mesh_sized(byte_colors, 400);
}

static void assert_same_floats(const float *a, const float *b, size_t n, const char *what)
{
    if (memcmp(a, b, n * 4) != 0)
        for (size_t i = 0; i < n; i++)
            if (memcmp(&a[i], &b[i], 4) != 0)
                fail_msg("%s[%zu]: %.9g != %.9g", what, i, (double)a[i], (double)b[i]);
}

static void assert_same_mesh(const geo_mesh *a, const geo_mesh *b, unsigned attrs)
{
    assert_int_equal(a->vertex_count, b->vertex_count);
    assert_int_equal(a->face_count, b->face_count);
    assert_int_equal(geo_mesh_attributes(b), attrs);
    assert_same_floats(a->positions, b->positions, (size_t)a->vertex_count * 3, "positions");
    if (attrs & GEO_ATTR_NORMAL)
        assert_same_floats(a->normals, b->normals, (size_t)a->vertex_count * 3, "normals");
    if (attrs & GEO_ATTR_UV)
        assert_same_floats(a->uvs, b->uvs, (size_t)a->vertex_count * 2, "uvs");
    if (attrs & GEO_ATTR_COLOR)
        assert_same_floats(a->colors, b->colors, (size_t)a->vertex_count * 4, "colors");
    assert_memory_equal(a->face_offsets, b->face_offsets, ((size_t)a->face_count + 1) * 4);
    assert_memory_equal(a->indices, b->indices, (size_t)a->face_offsets[a->face_count] * 4);
}

static geo_status read_text(const char *text, size_t size, const char *name, geo_mesh **out, geo_read_stats *stats)
{
    return geo_mesh_read_memory(text, size, name, NULL, out, stats);
}

/* Reads `text` as `name`, expecting failure with `status` and a message containing `needle`. */
static void expect_failure(const char *text, size_t size, const char *name, geo_status status, const char *needle)
{
    geo_mesh *m = NULL;
    geo_status s = read_text(text, size, name, &m, NULL);
    if (s == GEO_OK) {
        geo_mesh_destroy(m);
        fail_msg("%s: expected failure containing '%s', but it loaded", name, needle);
    }
    if (s != status || !strstr(geo_last_error(), needle))
        fail_msg("%s: got %s '%s', expected %s containing '%s'", name, geo_status_name(s), geo_last_error(),
                 geo_status_name(status), needle);
}

static geo_mesh *expect_load(const char *text, size_t size, const char *name, geo_read_stats *stats)
{
    geo_mesh *m = NULL;
    geo_status s = read_text(text, size, name, &m, stats);
    if (s)
        fail_msg("%s: %s", name, geo_last_error());
    return m;
}

#define TEXT(s) s, sizeof(s) - 1

static unsigned char *slurp(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *buf = malloc((size_t)n + 1);
    assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    *size = (size_t)n;
    return buf;
}

/* ---- round trips ---------------------------------------------------------- */

typedef struct encoding {
    const char *file;
    bool binary, big_endian;
} encoding;

static const encoding attribute_encodings[] = {
    {"rt.off", false, false}, {"rt_ascii.ply", false, false}, {"rt_le.ply", true, false}, {"rt_be.ply", true, true},
};

static void test_roundtrip_every_attribute(void **state)
{
    (void)state;
    for (int byte_colors = 0; byte_colors < 2; byte_colors++) {
        geo_mesh *m = make_mesh(byte_colors);
        for (size_t e = 0; e < sizeof attribute_encodings / sizeof attribute_encodings[0]; e++) {
            char path[512];
            test_tmp_path(attribute_encodings[e].file, path, sizeof path);
            geo_write_options wo = geo_write_options_default();
            wo.binary = attribute_encodings[e].binary;
            wo.big_endian = attribute_encodings[e].big_endian;
            assert_geo_ok(geo_mesh_write(path, m, &wo));
            geo_mesh *back;
            assert_geo_ok(geo_mesh_read(path, NULL, &back, NULL));
            assert_same_mesh(m, back, GEO_ATTR_NORMAL | GEO_ATTR_UV | GEO_ATTR_COLOR);
            geo_mesh_destroy(back);

            /* each attribute can be left out */
            wo.no_normals = true;
            wo.no_colors = byte_colors;
            wo.no_uvs = !byte_colors;
            assert_geo_ok(geo_mesh_write(path, m, &wo));
            assert_geo_ok(geo_mesh_read(path, NULL, &back, NULL));
            assert_same_mesh(m, back, byte_colors ? GEO_ATTR_UV : GEO_ATTR_COLOR);
            geo_mesh_destroy(back);
        }
        geo_mesh_destroy(m);
    }
}

/* Undirected edges used by other than exactly two faces. */
static uint32_t open_edges(const geo_mesh *m)
{
    uint32_t bad = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        uint32_t n = geo_mesh_face_size(m, f);
        const uint32_t *c = geo_mesh_face(m, f);
        for (uint32_t i = 0; i < n; i++) {
            uint32_t a = c[i], b = c[(i + 1) % n], uses = 0;
            for (uint32_t g = 0; g < m->face_count; g++) {
                uint32_t k = geo_mesh_face_size(m, g);
                const uint32_t *d = geo_mesh_face(m, g);
                for (uint32_t j = 0; j < k; j++) {
                    uint32_t x = d[j], y = d[(j + 1) % k];
                    uses += (x == a && y == b) || (x == b && y == a);
                }
            }
            bad += uses != 2;
        }
    }
    return bad;
}

static geo_mesh *make_cube(void)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (int i = 0; i < 8; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, (i & 1) ? 0.1f : -0.0f, (i & 2) ? 1.0f / 3 : 0.0f,
                                          (i & 4) ? 7e-3f : -2.5f, NULL));
    static const uint32_t quads[24] = {0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5};
    assert_geo_ok(geo_mesh_add_faces(m, quads, 6, 4));
    return m;
}

static void test_stl_roundtrip_welds_closed(void **state)
{
    (void)state;
    geo_mesh *cube = make_cube();
    for (int binary = 0; binary < 2; binary++) {
        char path[512];
        test_tmp_path(binary ? "cube_bin.stl" : "cube_ascii.stl", path, sizeof path);
        geo_write_options wo = geo_write_options_default();
        wo.binary = binary;
        assert_geo_ok(geo_mesh_write(path, cube, &wo));
        geo_mesh *back;
        geo_read_stats st;
        assert_geo_ok(geo_mesh_read(path, NULL, &back, &st));
        assert_int_equal(back->face_count, 12);
        assert_int_equal(back->vertex_count, 8); /* -0 and +0 corners welded too */
        assert_int_equal(st.positions, 36);
        assert_true(geo_mesh_is_triangles(back));
        assert_int_equal(open_edges(back), 0);
        assert_float_equal(geo_mesh_area(back), geo_mesh_area(cube), 1e-9);
        assert_float_equal(geo_mesh_volume(back), geo_mesh_volume(cube), 1e-9);
        /* every triangle is the fan of the original quad, corner by corner */
        for (uint32_t t = 0; t < 12; t++) {
            const uint32_t *q = geo_mesh_face(cube, t / 2);
            uint32_t fan[3] = {q[0], q[1 + t % 2], q[2 + t % 2]};
            for (int c = 0; c < 3; c++)
                for (int i = 0; i < 3; i++) {
                    float want = cube->positions[fan[c] * 3 + i];
                    float got = back->positions[geo_mesh_face(back, t)[c] * 3 + i];
                    assert_true(want == got); /* == : the reader keeps -0 as +0 */
                }
        }
        geo_mesh_destroy(back);
    }
    geo_mesh_destroy(cube);
}

static void put_u32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)v;
    p[1] = (unsigned char)(v >> 8);
    p[2] = (unsigned char)(v >> 16);
    p[3] = (unsigned char)(v >> 24);
}

static void put_f32(unsigned char *p, float f)
{
    uint32_t v;
    memcpy(&v, &f, 4);
    put_u32(p, v);
}

/* A binary STL of `count` triangles whose header says "solid". */
static unsigned char *binary_stl(uint32_t count, size_t *size)
{
    *size = 84 + 50 * (size_t)count;
    unsigned char *b = calloc(1, *size);
    memcpy(b, "solid exported by a tool that writes solid in binary headers", 60);
    put_u32(b + 80, count);
    for (uint32_t t = 0; t < count; t++)
        for (int c = 0; c < 3; c++)
            for (int i = 0; i < 3; i++)
                put_f32(b + 84 + 50 * t + 12 + 12 * c + 4 * i, (float)((c == i) + t));
    return b;
}

static void test_stl_detection_and_counts(void **state)
{
    (void)state;
    size_t size;
    unsigned char *b = binary_stl(5, &size);
    geo_read_stats st;
    geo_mesh *m = expect_load((const char *)b, size, "solid_header.stl", &st);
    assert_int_equal(m->face_count, 5);
    assert_int_equal(m->vertex_count, 15);
    geo_mesh_destroy(m);
    /* truncated: the declared count does not fit */
    expect_failure((const char *)b, size - 1, "short.stl", GEO_ERR_INVALID_DATA, "declares 5 triangles");
    /* a huge count fails at once */
    put_u32(b + 80, UINT32_MAX);
    expect_failure((const char *)b, size, "huge.stl", GEO_ERR_INVALID_DATA, "declares 4294967295 triangles");
    put_u32(b + 80, 5);
    /* NaN vertex */
    put_f32(b + 84 + 50 * 3 + 12 + 4, NAN);
    expect_failure((const char *)b, size, "nan.stl", GEO_ERR_INVALID_DATA, "byte 234: triangle 3");
    free(b);

    /* ASCII: facet normals are ignored, NaN ones included; two solids */
    static const char two[] = "solid a\nfacet normal nan nan nan\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                              "vertex 0 1 0\nendloop\nendfacet\nendsolid a\nSOLID b\n facet normal 0 0 1\n"
                              "  outer loop\n vertex 1 0 0\nvertex 0 1 0\n vertex 1 1 0\n endloop\n endfacet\n"
                              "endsolid b\n";
    m = expect_load(TEXT(two), "two.stl", &st);
    assert_int_equal(m->face_count, 2);
    assert_int_equal(m->vertex_count, 4);
    assert_int_equal(st.warning_count, 1);
    geo_mesh_destroy(m);
    expect_failure(TEXT("solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 nan\n"), "v.stl",
                   GEO_ERR_INVALID_DATA, "v.stl:4: vertex coordinate must be a finite number");
    expect_failure(TEXT("solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"), "t.stl",
                   GEO_ERR_INVALID_DATA, "file ends");
    expect_failure(TEXT(""), "empty.stl", GEO_ERR_INVALID_DATA, "empty");
}

/* ---- malformed input ------------------------------------------------------ */

static void test_huge_counts_fail_fast(void **state)
{
    (void)state;
    expect_failure(TEXT("OFF\n1000000000000 1 0\n0 0 0\n3 0 0 0\n"), "huge.off", GEO_ERR_INVALID_DATA,
                   "huge.off:2: header declares 1000000000000 vertices");
    expect_failure(TEXT("OFF\n3 4000000000000000000 0\n0 0 0\n"), "huge_faces.off", GEO_ERR_INVALID_DATA,
                   "header declares");
    expect_failure(TEXT("ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\n"
                        "property float z\nend_header\n0 0 0\n"),
                   "huge.ply", GEO_ERR_INVALID_DATA, "header declares 1000000000000 vertices");
    expect_failure(TEXT("ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                        "property float z\nelement face 99999999999\nproperty list uchar int vertex_indices\n"
                        "end_header\n"),
                   "huge_faces.ply", GEO_ERR_INVALID_DATA, "needs at least");
    /* an unknown element's count is checked too */
    expect_failure(TEXT("ply\nformat binary_big_endian 1.0\nelement junk 99999999999\nproperty double w\n"
                        "end_header\n"),
                   "junk.ply", GEO_ERR_INVALID_DATA, "needs at least");
    /* within the file but over the memory limit */
    static const char cube[] = "OFF\n8 1 0\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n3 0 1 2\n";
    geo_read_options o = geo_read_options_default();
    o.memory_limit = 64;
    geo_mesh *m = NULL;
    assert_int_equal(geo_mesh_read_memory(TEXT(cube), "limit.off", &o, &m, NULL), GEO_ERR_LIMIT);
    assert_non_null(strstr(geo_last_error(), "limit"));
    o.memory_limit = 0;
    assert_geo_ok(geo_mesh_read_memory(TEXT(cube), "limit.off", &o, &m, NULL));
    geo_mesh_destroy(m);
}

static void test_bad_indices_and_numbers(void **state)
{
    (void)state;
    static const char off[] = "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 3\n";
    expect_failure(TEXT(off), "idx.off", GEO_ERR_INVALID_DATA, "idx.off:7: face 1: vertex index 3 out of range");
    expect_failure(TEXT("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n"), "neg.off", GEO_ERR_INVALID_DATA,
                   "neg.off:6: face 0: vertex index -1");
    expect_failure(TEXT("OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n"), "nan.off", GEO_ERR_INVALID_DATA,
                   "nan.off:4: vertex coordinate must be a finite number, got 'nan'");
    expect_failure(TEXT("OFF\n3 1 0\n0 0 0\n1 -inf 0\n0 1 0\n3 0 1 2\n"), "inf.off", GEO_ERR_INVALID_DATA,
                   "inf.off:4:");
    expect_failure(TEXT("OFF\n3 1 0\n0 0 0\n1 1e39 0\n0 1 0\n3 0 1 2\n"), "big.off", GEO_ERR_INVALID_DATA,
                   "out of range");
    expect_failure(TEXT("OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n"), "x.off", GEO_ERR_INVALID_DATA,
                   "x.off:4: expected vertex coordinate, got 'x'");
    expect_failure(TEXT("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n"), "short.off", GEO_ERR_INVALID_DATA,
                   "short.off:2: header declares 3 vertices and 1 faces");
    expect_failure(TEXT("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n"), "short2.off", GEO_ERR_INVALID_DATA,
                   "file ends in face 0 of 1");

    static const char head[] = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                               "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                               "end_header\n";
    char buf[1024];
    snprintf(buf, sizeof buf, "%s0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n", head);
    expect_failure(buf, strlen(buf), "idx.ply", GEO_ERR_INVALID_DATA, "idx.ply:13: face 0: vertex index 5");
    snprintf(buf, sizeof buf, "%s0 0 0\n1 0\n0 1 0\n3 0 1 2\n", head);
    expect_failure(buf, strlen(buf), "few.ply", GEO_ERR_INVALID_DATA, "few.ply:11: vertex 1 has only 2 values");
    snprintf(buf, sizeof buf, "%s0 0 0\n1 0 0 7\n0 1 0\n3 0 1 2\n", head);
    expect_failure(buf, strlen(buf), "many.ply", GEO_ERR_INVALID_DATA, "many.ply:11: vertex 1 has more values");
    snprintf(buf, sizeof buf, "%s0 0 0\n1 0 0\n0 1 0\n300 0 1 2\n", head);
    expect_failure(buf, strlen(buf), "count.ply", GEO_ERR_INVALID_DATA, "list count");

    /* binary: locations are byte offsets */
    static const char bhead[] = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                                "property float y\nproperty float z\nelement face 1\n"
                                "property list uchar uint vertex_indices\nend_header\n";
    size_t h = sizeof bhead - 1, n = h + 36 + 13;
    memcpy(buf, bhead, h);
    for (int i = 0; i < 9; i++)
        put_f32((unsigned char *)buf + h + 4 * i, (float)i);
    buf[h + 36] = 3;
    put_u32((unsigned char *)buf + h + 37, 0);
    put_u32((unsigned char *)buf + h + 41, 1);
    put_u32((unsigned char *)buf + h + 45, 3);
    char needle[64];
    snprintf(needle, sizeof needle, "bin.ply: byte %zu: face 0: vertex index 3", h + 36);
    expect_failure(buf, n, "bin.ply", GEO_ERR_INVALID_DATA, needle);
    put_u32((unsigned char *)buf + h + 45, 2);
    geo_mesh *m = expect_load(buf, n, "bin.ply", NULL);
    assert_int_equal(m->face_count, 1);
    geo_mesh_destroy(m);
    put_f32((unsigned char *)buf + h + 16, INFINITY);
    snprintf(needle, sizeof needle, "byte %zu: vertex 1: property 'y' is not a finite", h + 12);
    expect_failure(buf, n, "inf.ply", GEO_ERR_INVALID_DATA, needle);

    /* a double beyond float range */
    expect_failure(TEXT("ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
                        "property double z\nend_header\n0 1e300 0\n"),
                   "d.ply", GEO_ERR_INVALID_DATA, "d.ply:8: vertex 0: property 'y' is not a finite");

    /* writers refuse what readers would reject, and leave no file */
    m = make_mesh(false);
    m->normals[7] = NAN;
    char path[512];
    test_tmp_path("nan_normal.ply", path, sizeof path);
    remove(path);
    assert_int_equal(geo_mesh_write(path, m, NULL), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "vertex 2 has a non-finite normal"));
    FILE *f = fopen(path, "rb");
    assert_null(f);
    geo_write_options wo = geo_write_options_default();
    wo.no_normals = true;
    assert_geo_ok(geo_mesh_write(path, m, &wo));
    geo_mesh_destroy(m);
}

/* Every strict prefix of a binary file fails; a text prefix fails unless the
 * cut falls inside its last line; nothing crashes. */
static void test_truncated_files(void **state)
{
    (void)state;
    geo_mesh *m = make_mesh_sized(true, 12);
    static const encoding encodings[] = {
        {"tr.off", false, false}, {"tr.ply", false, false}, {"tr_le.ply", true, false},
        {"tr_be.ply", true, true}, {"tr.stl", false, false}, {"tr_bin.stl", true, false},
    };
    /* a small mesh keeps this quick: the first 4 faces only */
    m->face_count = 4;
    for (size_t e = 0; e < sizeof encodings / sizeof encodings[0]; e++) {
        char path[512];
        test_tmp_path(encodings[e].file, path, sizeof path);
        geo_write_options wo = geo_write_options_default();
        wo.binary = encodings[e].binary;
        wo.big_endian = encodings[e].big_endian;
        assert_geo_ok(geo_mesh_write(path, m, &wo));
        size_t size;
        unsigned char *data = slurp(path, &size);
        size_t last_line = size - 1;
        while (last_line > 0 && data[last_line - 1] != '\n')
            last_line--;
        for (size_t len = 0; len < size; len++) {
            geo_mesh *back = NULL;
            geo_status s = geo_mesh_read_memory(data, len, encodings[e].file, NULL, &back, NULL);
            if (s == GEO_OK) {
                if (encodings[e].binary || len < last_line)
                    fail_msg("%s: prefix of %zu of %zu bytes loaded", encodings[e].file, len, size);
                geo_mesh_destroy(back);
            } else {
                assert_int_equal(s, GEO_ERR_INVALID_DATA);
                assert_non_null(strstr(geo_last_error(), encodings[e].file));
            }
        }
        free(data);
    }
    m->face_count = 60;
    geo_mesh_destroy(m);
}

/* Random byte edits of valid files (deterministic): each read loads a mesh
 * that passes geo_mesh_check or fails with invalid-data / limit, never worse. */
static void test_mutated_inputs(void **state)
{
    (void)state;
    geo_mesh *m = make_mesh_sized(true, 12);
    m->face_count = 4;
    static const encoding encodings[] = {
        {"mu.off", false, false}, {"mu.ply", false, false}, {"mu_le.ply", true, false},
        {"mu_be.ply", true, true}, {"mu.stl", false, false}, {"mu_bin.stl", true, false},
    };
    static const char alphabet[] = "0123456789 -+.eE\n#\xff\x00nainf";
    uint64_t rng = 7;
    /* GEO_TEST_MUTATIONS=N runs a longer search locally */
    int trials = getenv("GEO_TEST_MUTATIONS") ? atoi(getenv("GEO_TEST_MUTATIONS")) : 400;
    for (size_t e = 0; e < sizeof encodings / sizeof encodings[0]; e++) {
        char path[512];
        test_tmp_path(encodings[e].file, path, sizeof path);
        geo_write_options wo = geo_write_options_default();
        wo.binary = encodings[e].binary;
        wo.big_endian = encodings[e].big_endian;
        assert_geo_ok(geo_mesh_write(path, m, &wo));
        size_t size;
        unsigned char *data = slurp(path, &size);
        unsigned char *copy = malloc(size + 16);
        for (int trial = 0; trial < trials; trial++) {
            memcpy(copy, data, size);
            size_t n = size;
            int edits = 1 + (int)(splitmix(&rng) % 4);
            for (int k = 0; k < edits; k++) {
                size_t at = (size_t)(splitmix(&rng) % n);
                uint64_t kind = splitmix(&rng) % 3;
                if (kind == 0)
                    copy[at] = (unsigned char)splitmix(&rng);
                else if (kind == 1)
                    copy[at] = (unsigned char)alphabet[splitmix(&rng) % (sizeof alphabet - 1)];
                else
                    copy[at] ^= (unsigned char)(1u << (splitmix(&rng) % 8));
            }
            geo_mesh *back = NULL;
            geo_status s = geo_mesh_read_memory(copy, n, encodings[e].file, NULL, &back, NULL);
            if (s == GEO_OK) {
                assert_geo_ok(geo_mesh_check(back));
                geo_mesh_destroy(back);
            } else if (s != GEO_ERR_INVALID_DATA && s != GEO_ERR_LIMIT) {
                fail_msg("%s trial %d: %s: %s", encodings[e].file, trial, geo_status_name(s), geo_last_error());
            }
        }
        free(copy);
        free(data);
    }
    m->face_count = 60;
    geo_mesh_destroy(m);
}

/* ---- format variants ------------------------------------------------------ */

static void test_off_variants(void **state)
{
    (void)state;
    geo_read_stats st;
    /* comments, BOM, CRLF, counts on the keyword line */
    geo_mesh *m = expect_load(TEXT("\xEF\xBB\xBF# c\r\nOFF 4 1 0 # counts\r\n\r\n0 0 0\r\n1 0 0 # x\r\n0 1 0\r\n"
                                   "0 0 1\r\n4 0 1 2 3\r\n"),
                              "crlf.off", &st);
    assert_int_equal(m->vertex_count, 4);
    assert_int_equal(geo_mesh_face_size(m, 0), 4);
    geo_mesh_destroy(m);
    /* headerless */
    m = expect_load(TEXT("3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), "bare.off", NULL);
    assert_int_equal(m->face_count, 1);
    geo_mesh_destroy(m);
    /* COFF with 0..255 colours (and one without alpha), per-face colours warned */
    m = expect_load(TEXT("COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0\n0 1 0 0.5 0.25 1 0.5\n3 0 1 2 255 0 0\n"),
                    "c.off", &st);
    assert_non_null(m->colors);
    assert_true(m->colors[0] == 1.0f && m->colors[1] == 0.0f && m->colors[3] == 1.0f);
    assert_true(m->colors[5] == 1.0f && m->colors[7] == 1.0f);
    assert_true(m->colors[8] == 0.5f && m->colors[9] == 0.25f && m->colors[11] == 0.5f);
    assert_int_equal(st.warning_count, 1);
    assert_non_null(strstr(st.warnings[0], "per-face colours"));
    geo_mesh_destroy(m);
    /* STCNOFF: position, normal, colour, texture coordinate in that order */
    m = expect_load(TEXT("STCNOFF\n3 1 0\n0 0 0 0 0 1 1 0 0 1 0.25 0.75\n1 0 0 0 0 1 0 1 0 1 1 0\n"
                         "0 1 0 0 0 1 0 0 1 1 0 1\n3 0 1 2\n"),
                    "all.off", NULL);
    assert_int_equal(geo_mesh_attributes(m), GEO_ATTR_NORMAL | GEO_ATTR_UV | GEO_ATTR_COLOR);
    assert_true(m->normals[2] == 1.0f && m->uvs[0] == 0.25f && m->uvs[1] == 0.75f && m->colors[0] == 1.0f);
    geo_mesh_destroy(m);
    /* 4OFF divides by w; nOFF with 2 dimensions */
    m = expect_load(TEXT("4OFF\n3 1 0\n2 4 6 2\n1 0 0 1\n0 1 0 1\n3 0 1 2\n"), "h.off", NULL);
    assert_true(m->positions[0] == 1.0f && m->positions[1] == 2.0f && m->positions[2] == 3.0f);
    geo_mesh_destroy(m);
    m = expect_load(TEXT("nOFF\n2\n3 1 0\n0 0\n1 0\n0 1\n3 0 1 2\n"), "n.off", NULL);
    assert_true(m->positions[3] == 1.0f && m->positions[5] == 0.0f);
    geo_mesh_destroy(m);
    expect_failure(TEXT("4OFF\n1 0 0\n1 2 3 0\n"), "w0.off", GEO_ERR_INVALID_DATA, "w = 0");
    expect_failure(TEXT("PLY\n"), "notoff.off", GEO_ERR_INVALID_DATA, "not an OFF file");

    /* Geomview binary OFF: big-endian int32 and float32 */
    unsigned char b[256];
    size_t n = 0;
    memcpy(b, "OFF BINARY\n", 11);
    n = 11;
    uint32_t ints[3] = {3, 1, 0};
    for (int i = 0; i < 3; i++, n += 4) {
        b[n] = (unsigned char)(ints[i] >> 24); b[n + 1] = (unsigned char)(ints[i] >> 16);
        b[n + 2] = (unsigned char)(ints[i] >> 8); b[n + 3] = (unsigned char)ints[i];
    }
    float pos[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0.1f};
    for (int i = 0; i < 9; i++, n += 4) {
        uint32_t v;
        memcpy(&v, &pos[i], 4);
        b[n] = (unsigned char)(v >> 24); b[n + 1] = (unsigned char)(v >> 16);
        b[n + 2] = (unsigned char)(v >> 8); b[n + 3] = (unsigned char)v;
    }
    uint32_t face[5] = {3, 0, 1, 2, 0};
    for (int i = 0; i < 5; i++, n += 4) {
        b[n] = (unsigned char)(face[i] >> 24); b[n + 1] = (unsigned char)(face[i] >> 16);
        b[n + 2] = (unsigned char)(face[i] >> 8); b[n + 3] = (unsigned char)face[i];
    }
    m = expect_load((const char *)b, n, "bin.off", NULL);
    assert_int_equal(m->vertex_count, 3);
    assert_int_equal(m->face_count, 1);
    assert_true(m->positions[8] == 0.1f);
    geo_mesh_destroy(m);
    expect_failure((const char *)b, n - 5, "bin.off", GEO_ERR_INVALID_DATA, "file ends early");
}

static void test_ply_layouts(void **state)
{
    (void)state;
    /* unknown elements before and after, properties in odd order and types,
     * uchar colours, face properties besides the index list */
    static const char ply[] =
        "ply\r\nformat ascii 1.0\r\ncomment any\r\nobj_info x\r\nelement material 2\r\nproperty list uchar float k\r\n"
        "property int id\r\nelement vertex 3\r\nproperty double z\r\nproperty float quality\r\n"
        "property uchar red\r\nproperty uchar green\r\nproperty uchar blue\r\nproperty double x\r\n"
        "property float y\r\nproperty float texture_u\r\nproperty float texture_v\r\n"
        "property list uchar int junk\r\nelement face 2\r\nproperty uchar flags\r\n"
        "property list ushort uint vertex_index\r\nproperty list uchar float texcoord\r\n"
        "element edge 1\r\nproperty int vertex1\r\nproperty int vertex2\r\nend_header\r\n"
        "2 0.5 0.25 7\r\n0 9\r\n"
        "3 1 255 0 51 0.1 0 0.5 0.5 2 9 9\r\n0 1 0 255 0 1 0 1 0 0\r\n0 1 0 0 255 0 1 0 1 1 5\r\n"
        "0 3 0 1 2 6 0 0 1 0 0 1\r\n1 4 0 1 2 0 0\r\n"
        "0 1\r\n";
    geo_read_stats st;
    geo_mesh *m = expect_load(TEXT(ply), "layout.ply", &st);
    assert_int_equal(m->vertex_count, 3);
    assert_int_equal(m->face_count, 2);
    assert_int_equal(geo_mesh_face_size(m, 1), 4);
    assert_int_equal(geo_mesh_attributes(m), GEO_ATTR_UV | GEO_ATTR_COLOR);
    assert_true(m->positions[0] == 0.1f && m->positions[2] == 3.0f);
    assert_true(m->colors[0] == 1.0f && m->colors[2] == 51.0f / 255.0f && m->colors[3] == 1.0f);
    assert_true(m->uvs[0] == 0.5f);
    geo_mesh_destroy(m);

    /* big endian, short types, tristrips with restarts */
    unsigned char b[512];
    static const char head[] = "ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty short x\n"
                               "property short y\nproperty short z\nproperty ushort red\nproperty ushort green\n"
                               "property ushort blue\nelement tristrips 1\nproperty list int int vertex_indices\n"
                               "end_header\n";
    size_t n = sizeof head - 1;
    memcpy(b, head, n);
    for (int v = 0; v < 4; v++)
        for (int i = 0; i < 6; i++, n += 2) {
            int value = i < 3 ? (i == (v % 3)) * (v + 1) * (i == 2 ? -1 : 1) : 65535;
            b[n] = (unsigned char)((unsigned)value >> 8);
            b[n + 1] = (unsigned char)value;
        }
    int32_t strip[] = {6, 0, 1, 2, 3, -1, 1};
    for (size_t i = 0; i < sizeof strip / sizeof strip[0]; i++, n += 4) {
        uint32_t v = (uint32_t)strip[i];
        b[n] = (unsigned char)(v >> 24); b[n + 1] = (unsigned char)(v >> 16);
        b[n + 2] = (unsigned char)(v >> 8); b[n + 3] = (unsigned char)v;
    }
    m = expect_load((const char *)b, n, "strips.ply", NULL);
    assert_int_equal(m->face_count, 2);
    static const uint32_t want[6] = {0, 1, 2, 2, 1, 3}; /* second triangle's winding flipped */
    assert_memory_equal(m->indices, want, sizeof want);
    assert_true(m->positions[0] == 1.0f && m->positions[8] == -3.0f && m->colors[0] == 1.0f);
    geo_mesh_destroy(m);

    expect_failure(TEXT("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n"), "noy.ply",
                   GEO_ERR_INVALID_DATA, "lacks an x, y or z");
    expect_failure(TEXT("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n"), "type.ply",
                   GEO_ERR_INVALID_DATA, "type.ply:4: unknown property type 'float128'");
    expect_failure(TEXT("ply\nformat ascii 1.0\nelement vertex 0\n"), "nohead.ply", GEO_ERR_INVALID_DATA,
                   "without end_header");
}

/* ---- real files ----------------------------------------------------------- */

static int load_directory(const char *dir, geo_format format, int *loaded)
{
    DIR *d = opendir(dir);
    if (!d)
        return -1;
    struct dirent *e;
    int files = 0;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.')
            continue;
        char path[1536];
        snprintf(path, sizeof path, "%.1000s/%.255s", dir, e->d_name);
        geo_format f = format ? format : geo_format_from_path(path);
        if (f != GEO_FORMAT_OFF && f != GEO_FORMAT_PLY && f != GEO_FORMAT_STL)
            continue;
        geo_read_options o = geo_read_options_default();
        o.format = f;
        geo_mesh *m = NULL;
        geo_status s = geo_mesh_read(path, &o, &m, NULL);
        files++;
        /* broken on purpose: bad index, truncated data, missing list, empty, huge count */
        static const char *broken[] = {"invalid.off", "pond.0.ply", "issue623.ply", "empty.off", "empty.ply",
                                       "OutOfMemory.off"};
        bool must_fail = false;
        for (size_t i = 0; i < sizeof broken / sizeof broken[0]; i++)
            must_fail |= strcmp(e->d_name, broken[i]) == 0;
        if (must_fail != (s != GEO_OK))
            fail_msg("%s: %s", path, s ? geo_last_error() : "loaded, but is broken");
        if (s == GEO_OK) {
            assert_geo_ok(geo_mesh_check(m));
            (*loaded)++;
            geo_mesh_destroy(m);
        } else {
            if (s != GEO_ERR_INVALID_DATA && s != GEO_ERR_LIMIT)
                fail_msg("%s: unexpected status %s: %s", path, geo_status_name(s), geo_last_error());
            if (strncmp(geo_last_error(), path, strlen(path)) != 0)
                fail_msg("%s: message does not name the file: %s", path, geo_last_error());
            print_message("  %s\n", geo_last_error());
        }
    }
    closedir(d);
    return files;
}

static void expect_counts(const char *path, geo_format format, uint32_t vertices, uint32_t faces)
{
    geo_read_options o = geo_read_options_default();
    o.format = format;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_read(path, &o, &m, NULL));
    if (m->vertex_count != vertices || m->face_count != faces)
        fail_msg("%s: %u vertices %u faces, expected %u %u", path, m->vertex_count, m->face_count, vertices, faces);
    geo_mesh_destroy(m);
}

#ifdef GEO_TEST_HAVE_ASSIMP
/* Distinct tuples of `width` floats among `count` (by value, -0 == +0 as the
 * STL weld treats them; no NaN reaches here). */
static const float *tuple_base;
static size_t tuple_width;
static int tuple_compare(const void *a, const void *b)
{
    const float *x = tuple_base + *(const uint32_t *)a * tuple_width;
    const float *y = tuple_base + *(const uint32_t *)b * tuple_width;
    for (size_t i = 0; i < tuple_width; i++)
        if (x[i] != y[i])
            return x[i] < y[i] ? -1 : 1;
    return 0;
}

static uint32_t distinct_tuples(const float *data, size_t width, const uint32_t *subset, uint32_t count)
{
    if (!count)
        return 0;
    uint32_t *order = malloc((size_t)count * 4);
    memcpy(order, subset, (size_t)count * 4);
    tuple_base = data;
    tuple_width = width;
    qsort(order, count, 4, tuple_compare);
    uint32_t distinct = 1;
    for (uint32_t i = 1; i < count; i++)
        distinct += tuple_compare(&order[i - 1], &order[i]) != 0;
    free(order);
    return distinct;
}

/* Vertices faces reference (all of them for a point cloud), deduplicated. */
static uint32_t referenced(const geo_mesh *m, uint32_t **out)
{
    uint32_t n = 0;
    unsigned char *used = calloc(m->vertex_count + 1, 1);
    for (uint32_t i = 0; i < m->face_offsets[m->face_count]; i++)
        used[m->indices[i]] = 1;
    *out = malloc(((size_t)m->vertex_count + 1) * 4);
    for (uint32_t v = 0; v < m->vertex_count; v++)
        if (used[v] || m->face_count == 0)
            (*out)[n++] = v;
    free(used);
    return n;
}

/* Our vertices as interleaved tuples of position and the attributes given. */
static float *interleave(const geo_mesh *m, unsigned attrs, size_t *width)
{
    size_t w = 3 + ((attrs & GEO_ATTR_NORMAL) ? 3 : 0) + ((attrs & GEO_ATTR_UV) ? 2 : 0) +
               ((attrs & GEO_ATTR_COLOR) ? 4 : 0);
    float *t = malloc(((size_t)m->vertex_count + 1) * w * 4);
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        float *p = t + v * w;
        memcpy(p, m->positions + v * 3, 12);
        p += 3;
        if (attrs & GEO_ATTR_NORMAL) {
            memcpy(p, m->normals + v * 3, 12);
            p += 3;
        }
        if (attrs & GEO_ATTR_UV) {
            memcpy(p, m->uvs + v * 2, 8);
            p += 2;
        }
        if (attrs & GEO_ATTR_COLOR)
            memcpy(p, m->colors + v * 4, 16);
    }
    *width = w;
    return t;
}

/* Assimp, after JoinIdenticalVertices, against our reader: equal face
 * counts, equal numbers of distinct positions, and for OFF/PLY (where
 * assimp's vertex carries the file's attributes) the vertex count once our
 * identical vertices are merged too. STL vertices in assimp also carry the
 * facet normal, so only positions compare there. */
static void compare_with_assimp(const char *path, geo_format format)
{
    geo_read_options o = geo_read_options_default();
    o.format = format;
    geo_mesh *m;
    if (geo_mesh_read(path, &o, &m, NULL) != GEO_OK)
        return; /* rejected: load_directory checked the message */
    const struct aiScene *scene = aiImportFile(path, aiProcess_JoinIdenticalVertices);
    if (!scene) {
        print_message("  assimp cannot read %s: %s\n", path, aiGetErrorString());
        geo_mesh_destroy(m);
        return;
    }
    uint32_t faces = 0, vertices = 0;
    for (unsigned i = 0; i < scene->mNumMeshes; i++) {
        const struct aiMesh *am = scene->mMeshes[i];
        vertices += am->mNumVertices;
        for (unsigned f = 0; f < am->mNumFaces; f++)
            faces += am->mFaces[f].mNumIndices >= 3;
    }
    float *apos = malloc(((size_t)vertices + 1) * 12);
    uint32_t *all = malloc(((size_t)vertices + 1) * 4);
    uint32_t k = 0;
    for (unsigned i = 0; i < scene->mNumMeshes; i++)
        for (unsigned v = 0; v < scene->mMeshes[i]->mNumVertices; v++, k++) {
            const struct aiVector3D *p = &scene->mMeshes[i]->mVertices[v];
            apos[k * 3] = p->x;
            apos[k * 3 + 1] = p->y;
            apos[k * 3 + 2] = p->z;
            all[k] = k;
        }
    uint32_t assimp_positions = distinct_tuples(apos, 3, all, vertices);
    uint32_t *ref;
    uint32_t nref = referenced(m, &ref);
    uint32_t our_positions = distinct_tuples(m->positions, 3, ref, nref);
    if (faces != m->face_count || assimp_positions != our_positions)
        fail_msg("%s: assimp %u faces %u positions, libgeo %u faces %u positions", path, faces, assimp_positions,
                 m->face_count, our_positions);
    if (format != GEO_FORMAT_STL) {
        size_t width;
        float *tuples = interleave(m, geo_mesh_attributes(m), &width);
        uint32_t ours = distinct_tuples(tuples, width, ref, nref);
        free(tuples);
        /* assimp merges attributes within 1e-5 (its epsilon), we keep every
         * distinct value: equal without attributes, a little above with them */
        bool exact = geo_mesh_attributes(m) == 0;
        if (exact ? ours != vertices : (ours < vertices || ours > vertices + vertices / 100))
            fail_msg("%s: assimp %u vertices, libgeo %u after merging identical ones", path, vertices, ours);
    }
    print_message("  %s: %u faces and %u distinct positions, as assimp\n", path, faces, our_positions);
    free(ref);
    free(apos);
    free(all);
    aiReleaseImport(scene);
    geo_mesh_destroy(m);
}
#endif

#ifdef GEO_TEST_HAVE_ASSIMP
static bool close_enough(float a, float b, bool exact)
{
    return exact ? a == b : fabsf(a - b) <= 1e-6f * (fabsf(a) > 1.0f ? fabsf(a) : 1.0f);
}

/* Our writers read by a peer: assimp sees the same polygons, corner by corner,
 * with the same positions, normals, texture coordinates and colours (exact
 * for binary encodings; assimp's text parser is not correctly rounded). */
static void test_written_files_read_by_assimp(void **state)
{
    (void)state;
    geo_mesh *m = make_mesh_sized(true, 400);
    uint64_t rng = 99;
    for (uint32_t i = 0; i < m->vertex_count * 3; i++) {
        m->positions[i] = unit_float(&rng) * 200.0f - 100.0f;
        m->normals[i] = unit_float(&rng) * 2.0f - 1.0f;
    }
    for (uint32_t i = 0; i < m->vertex_count * 2; i++)
        m->uvs[i] = unit_float(&rng);
    m->face_count = 60; /* without the 300-gon: assimp's OFF reader drops faces of more than 9 corners */
    static const encoding encodings[] = {
        {"peer.off", false, false}, {"peer_ascii.ply", false, false}, {"peer_le.ply", true, false},
        {"peer_be.ply", true, true}, {"peer.stl", false, false}, {"peer_bin.stl", true, false},
    };
    for (size_t e = 0; e < sizeof encodings / sizeof encodings[0]; e++) {
        char path[512];
        test_tmp_path(encodings[e].file, path, sizeof path);
        geo_write_options wo = geo_write_options_default();
        wo.binary = encodings[e].binary;
        wo.big_endian = encodings[e].big_endian;
        assert_geo_ok(geo_mesh_write(path, m, &wo));
        const struct aiScene *scene = aiImportFile(path, 0);
        if (!scene)
            fail_msg("assimp cannot read our %s: %s", path, aiGetErrorString());
        assert_int_equal(scene->mNumMeshes, 1);
        const struct aiMesh *am = scene->mMeshes[0];
        bool stl = strstr(encodings[e].file, ".stl") != NULL, ply = strstr(encodings[e].file, ".ply") != NULL;
        bool exact = encodings[e].binary;
        uint64_t want_faces = stl ? geo_mesh_triangle_count(m) : m->face_count;
        assert_int_equal(am->mNumFaces, want_faces);
        uint32_t af = 0;
        for (uint32_t f = 0; f < m->face_count; f++) {
            uint32_t n = geo_mesh_face_size(m, f);
            const uint32_t *c = geo_mesh_face(m, f);
            uint32_t pieces = stl ? n - 2 : 1;
            for (uint32_t t = 0; t < pieces; t++, af++) {
                const struct aiFace *face = &am->mFaces[af];
                uint32_t corners = stl ? 3 : n;
                assert_int_equal(face->mNumIndices, corners);
                for (uint32_t k = 0; k < corners; k++) {
                    uint32_t ours = stl ? (k == 0 ? c[0] : c[t + k]) : c[k];
                    unsigned theirs = face->mIndices[k];
                    const float *p = m->positions + ours * 3;
                    const struct aiVector3D *q = &am->mVertices[theirs];
                    if (!close_enough(p[0], q->x, exact) || !close_enough(p[1], q->y, exact) ||
                        !close_enough(p[2], q->z, exact))
                        fail_msg("%s: face %u corner %u: position differs", path, f, k);
                    if (!ply)
                        continue;
                    const float *nn = m->normals + ours * 3;
                    assert_non_null(am->mNormals);
                    assert_true(close_enough(nn[0], am->mNormals[theirs].x, exact) &&
                                close_enough(nn[2], am->mNormals[theirs].z, exact));
                    assert_non_null(am->mTextureCoords[0]);
                    assert_true(close_enough(m->uvs[ours * 2], am->mTextureCoords[0][theirs].x, exact));
                    assert_non_null(am->mColors[0]);
                    assert_true(fabsf(m->colors[ours * 4] - am->mColors[0][theirs].r) <= 1e-6f &&
                                fabsf(m->colors[ours * 4 + 3] - am->mColors[0][theirs].a) <= 1e-6f);
                }
            }
        }
        aiReleaseImport(scene);
    }
    m->face_count = 61;
    geo_mesh_destroy(m);
}
#endif

static void test_assimp_models(void **state)
{
    (void)state;
    const char *root = getenv("ASSIMP_MODELS");
    if (!root)
        root = "/usr/share/assimp/models";
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/OFF", root);
    DIR *probe = opendir(dir);
    if (!probe) {
        print_message("skip: %s not found (Debian package assimp-testmodels)\n", dir);
        skip();
    }
    closedir(probe);
    static const struct {
        const char *sub;
        geo_format format;
    } dirs[] = {{"OFF", GEO_FORMAT_OFF}, {"PLY", GEO_FORMAT_PLY}, {"STL", GEO_FORMAT_STL}, {"invalid", 0}};
    int total = 0, loaded = 0;
    for (size_t i = 0; i < sizeof dirs / sizeof dirs[0]; i++) {
        snprintf(dir, sizeof dir, "%s/%s", root, dirs[i].sub);
        int n = load_directory(dir, dirs[i].format, &loaded);
        if (n > 0)
            total += n;
    }
    print_message("  %d of %d files loaded\n", loaded, total);
#ifdef GEO_TEST_HAVE_ASSIMP
    for (size_t i = 0; i < 3; i++) {
        snprintf(dir, sizeof dir, "%s/%s", root, dirs[i].sub);
        DIR *d = opendir(dir);
        struct dirent *e;
        while (d && (e = readdir(d))) {
            char path[1536];
            snprintf(path, sizeof path, "%.1000s/%.255s", dir, e->d_name);
            if (e->d_name[0] != '.' && strcmp(e->d_name, "formatDetection") != 0)
                compare_with_assimp(path, dirs[i].format);
        }
        if (d)
            closedir(d);
    }
#else
    print_message("  (built without assimp: no comparison of counts)\n");
#endif
    assert_int_equal(loaded, total - 6);

    /* counts from the files' own headers, and the same model in two encodings */
    char path[1024];
    snprintf(path, sizeof path, "%s/OFF/Wuson.off", root);
    expect_counts(path, GEO_FORMAT_OFF, 3205, 3732);
    snprintf(path, sizeof path, "%s/PLY/Wuson.ply", root);
    expect_counts(path, GEO_FORMAT_PLY, 11184, 3732);
    snprintf(path, sizeof path, "%s/PLY/cube_binary.ply", root);
    expect_counts(path, GEO_FORMAT_PLY, 8, 12);
    snprintf(path, sizeof path, "%s/STL/Spider_binary.stl", root);
    size_t size;
    unsigned char *data = slurp(path, &size);
    uint32_t tris = (uint32_t)data[80] | (uint32_t)data[81] << 8 | (uint32_t)data[82] << 16 | (uint32_t)data[83] << 24;
    free(data);
    geo_mesh *bin, *ascii;
    assert_geo_ok(geo_mesh_read(path, NULL, &bin, NULL));
    snprintf(path, sizeof path, "%s/STL/Spider_ascii.stl", root);
    assert_geo_ok(geo_mesh_read(path, NULL, &ascii, NULL));
    assert_int_equal(bin->face_count, tris);
    assert_int_equal(ascii->face_count, tris);
    assert_int_equal(ascii->vertex_count, bin->vertex_count);
    assert_true(bin->vertex_count < tris * 3);
    geo_mesh_destroy(bin);
    geo_mesh_destroy(ascii);
    snprintf(path, sizeof path, "%s/STL/triangle_with_two_solids.stl", root);
    expect_counts(path, GEO_FORMAT_STL, 6, 2);
    snprintf(path, sizeof path, "%s/invalid/OutOfMemory.off", root);
    geo_mesh *m = NULL;
    assert_int_equal(geo_mesh_read(path, NULL, &m, NULL), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "353535235358"));
}

/* Vertex and face counts from an OFF header, parsed independently. */
static bool off_header_counts(const char *path, long *v, long *f)
{
    FILE *in = fopen(path, "r");
    if (!in)
        return false;
    char line[4096];
    bool keyword = false, ok = false;
    while (fgets(line, sizeof line, in)) {
        char *p = line + strspn(line, " \t\r\n");
        if (*p == '#' || *p == '\0')
            continue;
        if (!keyword && strstr(p, "OFF")) {
            keyword = true;
            continue;
        }
        ok = sscanf(p, "%ld %ld", v, f) == 2;
        break;
    }
    fclose(in);
    return ok;
}

static void test_cgal_data(void **state)
{
    (void)state;
    const char *tarball = getenv("CGAL_DATA_TAR");
    if (!tarball)
        tarball = "/usr/share/doc/libcgal-dev/data.tar.gz";
    FILE *probe = fopen(tarball, "rb");
    if (!probe) {
        print_message("skip: %s not found (Debian package libcgal-dev)\n", tarball);
        skip();
    }
    fclose(probe);
    static const char *files[] = {
        "data/meshes/mesh_with_colors.off", "data/meshes/cactus.off",       "data/meshes/cube4-shuffled.off",
        "data/meshes/mpi_triang.off",       "data/meshes/cube_poly.off",    "data/meshes/negative.off",
        "data/meshes/plane.off",            "data/meshes/polygon_mesh.off", "data/meshes/elephant.off",
        "data/meshes/bunny00.off",          "data/points_3/kitten.off",     "data/meshes/cross_quad.off",
    };
    char dir[512], cmd[4096];
    test_tmp_path("cgal", dir, sizeof dir);
    int n = snprintf(cmd, sizeof cmd, "mkdir -p '%s' && tar -xzf '%s' -C '%s'", dir, tarball, dir);
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++)
        n += snprintf(cmd + n, sizeof cmd - (size_t)n, " %s", files[i]);
    assert_int_equal(system(cmd), 0);
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, files[i]);
        long v, f;
        assert_true(off_header_counts(path, &v, &f));
        geo_mesh *m;
        assert_geo_ok(geo_mesh_read(path, NULL, &m, NULL));
        if (m->vertex_count != (uint32_t)v || m->face_count != (uint32_t)f)
            fail_msg("%s: read %u/%u, header says %ld/%ld", path, m->vertex_count, m->face_count, v, f);
        assert_geo_ok(geo_mesh_check(m));
        /* and it survives binary PLY bit for bit */
        char out[1024];
        snprintf(out, sizeof out, "%s/copy.ply", dir);
        geo_write_options wo = geo_write_options_default();
        wo.binary = true;
        assert_geo_ok(geo_mesh_write(out, m, &wo));
        geo_mesh *back;
        assert_geo_ok(geo_mesh_read(out, NULL, &back, NULL));
        assert_same_mesh(m, back, geo_mesh_attributes(m));
        geo_mesh_destroy(back);
        geo_mesh_destroy(m);
    }
}

/* Integers past 64 bits are errors with file:line, never values modulo 2^64:
 * 18446744073709551616 once read as 0 and 18446744073709551619 as 3. */
static void test_integer_overflow(void **state)
{
    (void)state;
    expect_failure(TEXT("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 18446744073709551616\n"), "index.off",
                   GEO_ERR_INVALID_DATA, "index.off:6: vertex index out of range");
    expect_failure(TEXT("OFF\n18446744073709551619 0 0\n0 0 0\n1 0 0\n0 1 0\n"), "nv.off", GEO_ERR_INVALID_DATA,
                   "nv.off:2: vertex count out of range");
    expect_failure(TEXT("18446744073709551619 1 0\n0 0 0\n"), "bare.off", GEO_ERR_INVALID_DATA,
                   "bare.off:1: vertex count out of range");
    expect_failure(TEXT("OFF\n3 18446744073709551617 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), "nf.off",
                   GEO_ERR_INVALID_DATA, "nf.off:2: face count out of range");
    expect_failure(TEXT("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n18446744073709551619 0 1 2\n"), "corners.off",
                   GEO_ERR_INVALID_DATA, "corners.off:6: face corner count out of range");
    expect_failure(TEXT("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                        "0 0 0\n1 0 0\n0 1 0\n3 0 1 18446744073709551616\n"),
                   "index.ply", GEO_ERR_INVALID_DATA, "index.ply:13: vertex index out of range");
    expect_failure(TEXT("ply\nformat ascii 1.0\nelement vertex 18446744073709551619\nproperty float x\n"
                        "property float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n"),
                   "count.ply", GEO_ERR_INVALID_DATA, "count.ply:3: element count out of range");
    expect_failure(TEXT("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                        "property float z\nelement face 18446744073709551617\nproperty list uchar int "
                        "vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"),
                   "faces.ply", GEO_ERR_INVALID_DATA, "faces.ply:7: element count out of range");
    /* the largest values still parse (and fail only on their meaning) */
    expect_failure(TEXT("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9223372036854775807\n"), "max.off",
                   GEO_ERR_INVALID_DATA, "max.off:6:");
}

/* What a truncated binary file is, with a byte offset rather than "line 0". */
static void test_binary_messages(void **state)
{
    (void)state;
    unsigned char header[80];
    memset(header, 0, sizeof header);
    expect_failure((const char *)header, sizeof header, "header.stl", GEO_ERR_INVALID_DATA,
                   "header.stl: 80 bytes of binary data: a binary STL cut short");
    memcpy(header, "solid x", 7);
    expect_failure((const char *)header, sizeof header, "solid80.stl", GEO_ERR_INVALID_DATA, "binary STL cut short");
    expect_failure(TEXT("hello"), "text.stl", GEO_ERR_INVALID_DATA, "text.stl:1: expected 'solid', got 'hello'");
    /* binary OFF, homogeneous (big-endian counts 3 1 0, then x y z w per
     * vertex): vertex 0 has w = 0, reported at its byte offset */
    unsigned char off[12 + 12 + 48 + 20];
    memset(off, 0, sizeof off);
    memcpy(off, "4OFF BINARY\n", 12);
    off[15] = 3;
    off[19] = 1;
    for (int v = 1; v < 3; v++)
        memcpy(off + 24 + 16 * v + 12, "\x3f\x80\x00\x00", 4); /* w = 1.0f */
    off[72 + 3] = 3;
    off[72 + 11] = 1;
    off[72 + 15] = 2;
    expect_failure((const char *)off, sizeof off, "w0.off", GEO_ERR_INVALID_DATA,
                   "w0.off: byte 24: vertex 0 has homogeneous coordinate w = 0");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roundtrip_every_attribute),
        cmocka_unit_test(test_stl_roundtrip_welds_closed),
        cmocka_unit_test(test_stl_detection_and_counts),
        cmocka_unit_test(test_huge_counts_fail_fast),
        cmocka_unit_test(test_bad_indices_and_numbers),
        cmocka_unit_test(test_integer_overflow),
        cmocka_unit_test(test_binary_messages),
        cmocka_unit_test(test_truncated_files),
        cmocka_unit_test(test_mutated_inputs),
        cmocka_unit_test(test_off_variants),
        cmocka_unit_test(test_ply_layouts),
        cmocka_unit_test(test_assimp_models),
#ifdef GEO_TEST_HAVE_ASSIMP
        cmocka_unit_test(test_written_files_read_by_assimp),
#endif
        cmocka_unit_test(test_cgal_data),
    };
    if (getenv("GEO_TEST_FILTER"))
        cmocka_set_test_filter(getenv("GEO_TEST_FILTER"));
    return cmocka_run_group_tests(tests, NULL, NULL);
}
