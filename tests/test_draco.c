/* Draco compression: quantisation bound, counts, byte-for-byte agreement
 * with the draco_encoder tool, and malformed data. */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "geo/draco.h"
#include "geo/io.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static uint64_t splitmix(uint64_t *state)
{
    uint64_t z = (*state += UINT64_C(0x9E3779B97F4A7C15));
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

/* A UV sphere with normals and texture coordinates: rings x segments grid,
 * each cell split in two triangles; the seam column is duplicated. */
static geo_mesh *make_sphere(uint32_t rings, uint32_t segments)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    uint32_t first;
    assert_geo_ok(geo_mesh_add_vertices(m, (rings + 1) * (segments + 1), &first));
    assert_geo_ok(geo_mesh_enable_attributes(m, GEO_ATTR_NORMAL | GEO_ATTR_UV));
    for (uint32_t r = 0; r <= rings; r++)
        for (uint32_t s = 0; s <= segments; s++) {
            uint32_t v = r * (segments + 1) + s;
            double theta = M_PI * r / rings, phi = 2 * M_PI * s / segments;
            double n[3] = {sin(theta) * cos(phi), sin(theta) * sin(phi), cos(theta)};
            for (int k = 0; k < 3; k++) {
                m->normals[3 * v + k] = (float)n[k];
                m->positions[3 * v + k] = (float)(2.5 * n[k] + (k == 0 ? 10.0 : 0.0));
            }
            m->uvs[2 * v] = (float)s / segments;
            m->uvs[2 * v + 1] = (float)r / rings;
        }
    for (uint32_t r = 0; r < rings; r++)
        for (uint32_t s = 0; s < segments; s++) {
            uint32_t a = r * (segments + 1) + s, b = a + 1, c = a + segments + 1, d = c + 1;
            if (r > 0) {
                uint32_t t[3] = {a, c, b};
                assert_geo_ok(geo_mesh_add_face(m, t, 3));
            }
            if (r + 1 < rings) {
                uint32_t t[3] = {b, c, d};
                assert_geo_ok(geo_mesh_add_face(m, t, 3));
            }
        }
    return m;
}

/* Vertex order of the decoded mesh: positions sorted by x for range search. */
static const float *sort_keys;
static int by_x(const void *a, const void *b)
{
    float xa = sort_keys[3 * *(const uint32_t *)a], xb = sort_keys[3 * *(const uint32_t *)b];
    return (xa > xb) - (xa < xb);
}

/* For every vertex of `a` that a face uses, some vertex of `b` lies within
 * `bound` in every coordinate, and their normals / uvs agree within the
 * given tolerances (negative: not compared). Returns how many failed. */
static uint32_t unmatched(const geo_mesh *a, const geo_mesh *b, double bound, double normal_cos, double uv_bound)
{
    uint32_t *order = malloc(sizeof *order * (b->vertex_count ? b->vertex_count : 1));
    assert_non_null(order);
    for (uint32_t i = 0; i < b->vertex_count; i++)
        order[i] = i;
    sort_keys = b->positions;
    qsort(order, b->vertex_count, sizeof *order, by_x);
    char *used = calloc(a->vertex_count + 1, 1);
    assert_non_null(used);
    for (uint32_t i = 0; i < a->face_offsets[a->face_count]; i++)
        used[a->indices[i]] = 1;
    uint32_t missing = 0;
    for (uint32_t v = 0; v < a->vertex_count; v++) {
        if (!used[v])
            continue;
        const float *p = a->positions + 3 * v;
        size_t lo = 0, hi = b->vertex_count;
        while (lo < hi) {
            size_t mid = (lo + hi) / 2;
            if (b->positions[3 * order[mid]] < p[0] - bound)
                lo = mid + 1;
            else
                hi = mid;
        }
        int found = 0;
        for (size_t i = lo; i < b->vertex_count && !found; i++) {
            const float *q = b->positions + 3 * order[i];
            if (q[0] > p[0] + bound)
                break;
            if (fabs(q[1] - p[1]) > bound || fabs(q[2] - p[2]) > bound || fabs(q[0] - p[0]) > bound)
                continue;
            uint32_t w = order[i];
            if (normal_cos >= 0 && a->normals && b->normals) {
                const float *na = a->normals + 3 * v, *nb = b->normals + 3 * w;
                double dot = na[0] * nb[0] + na[1] * nb[1] + na[2] * nb[2];
                if (dot < normal_cos)
                    continue;
            }
            if (uv_bound >= 0 && a->uvs && b->uvs &&
                (fabs(a->uvs[2 * v] - b->uvs[2 * w]) > uv_bound ||
                 fabs(a->uvs[2 * v + 1] - b->uvs[2 * w + 1]) > uv_bound))
                continue;
            found = 1;
        }
        missing += !found;
    }
    free(used);
    free(order);
    return missing;
}

static void round_trip(const geo_mesh *m, int qp, int level)
{
    geo_draco_options o = geo_draco_options_default();
    o.position_bits = qp;
    o.compression_level = level;
    void *data;
    size_t size;
    geo_draco_stats st;
    assert_geo_ok(geo_draco_encode(m, &o, &data, &size, &st));
    assert_int_equal(st.bytes, size);
    geo_mesh *d;
    assert_geo_ok(geo_draco_decode(data, size, "rt.drc", NULL, &d));
    geo_draco_free(data);
    assert_int_equal(d->face_count, m->face_count);
    assert_true(geo_mesh_is_triangles(d));
    double bound = geo_mesh_diagonal(m) / ldexp(1.0, qp);
    /* both directions: nothing lost, nothing invented */
    assert_int_equal(unmatched(m, d, bound, -1, -1), 0);
    assert_int_equal(unmatched(d, m, bound, -1, -1), 0);
    /* a looser bound must not be needed: a much tighter one fails somewhere */
    if (qp <= 12)
        assert_true(unmatched(m, d, bound / 64, -1, -1) > 0);
    double area = geo_mesh_area(m), darea = geo_mesh_area(d);
    assert_true(fabs(darea - area) <= 1e-2 * area);
    geo_mesh_destroy(d);
}

static void test_round_trip_sphere(void **state)
{
    (void)state;
    if (!geo_draco_available())
        skip();
    geo_mesh *m = make_sphere(24, 48);
    round_trip(m, 11, 7);
    round_trip(m, 8, 10);
    round_trip(m, 14, GEO_DRACO_LEVEL_FASTEST);

    /* normals within the octahedral quantisation, uvs within range / 2^qt */
    void *data;
    size_t size;
    assert_geo_ok(geo_draco_encode(m, NULL, &data, &size, NULL));
    geo_mesh *d;
    assert_geo_ok(geo_draco_decode(data, size, NULL, NULL, &d));
    geo_draco_free(data);
    assert_non_null(d->normals);
    assert_non_null(d->uvs);
    double bound = geo_mesh_diagonal(m) / ldexp(1.0, 11);
    assert_int_equal(unmatched(m, d, bound, cos(2.0 * M_PI / 180.0), 1.0 / ldexp(1.0, 10)), 0);
    geo_mesh_destroy(d);

    /* dropping attributes is honoured */
    geo_draco_options o = geo_draco_options_default();
    o.no_normals = o.no_uvs = true;
    assert_geo_ok(geo_draco_encode(m, &o, &data, &size, NULL));
    assert_geo_ok(geo_draco_decode(data, size, NULL, NULL, &d));
    geo_draco_free(data);
    assert_null(d->normals);
    assert_null(d->uvs);
    geo_mesh_destroy(d);
    geo_mesh_destroy(m);
}

static void test_round_trip_bunny(void **state)
{
    (void)state;
    char buf[4096];
    if (!geo_draco_available())
        skip();
    const char *path = test_shared_data("models/bunny-small.obj", buf, sizeof buf);
    if (!path)
        skip();
    geo_mesh *m;
    assert_geo_ok(geo_mesh_read(path, NULL, &m, NULL));
    round_trip(m, 11, 7);
    round_trip(m, 10, 3);
    geo_mesh_destroy(m);
}

static void test_polygons_fanned(void **state)
{
    (void)state;
    if (!geo_draco_available())
        skip();
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    static const float cube[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                     {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    static const uint32_t quads[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                         {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    for (int i = 0; i < 8; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, cube[i][0], cube[i][1], cube[i][2], NULL));
    for (int i = 0; i < 6; i++)
        assert_geo_ok(geo_mesh_add_face(m, quads[i], 4));
    void *data;
    size_t size;
    geo_draco_stats st;
    assert_geo_ok(geo_draco_encode(m, NULL, &data, &size, &st));
    assert_int_equal(st.triangles, 12);
    geo_mesh *d;
    assert_geo_ok(geo_draco_decode(data, size, NULL, NULL, &d));
    geo_draco_free(data);
    assert_int_equal(d->face_count, 12);
    assert_true(fabs(geo_mesh_volume(d) - 1.0) < 1e-3);
    geo_mesh_destroy(d);
    geo_mesh_destroy(m);
}

static void test_bad_options(void **state)
{
    (void)state;
    if (!geo_draco_available())
        skip();
    geo_mesh *m = make_sphere(4, 8);
    geo_draco_options o = geo_draco_options_default();
    void *data;
    size_t size;
    o.position_bits = 31;
    assert_int_equal(geo_draco_encode(m, &o, &data, &size, NULL), GEO_ERR_INVALID_ARGUMENT);
    o = geo_draco_options_default();
    o.compression_level = 11;
    assert_int_equal(geo_draco_encode(m, &o, &data, &size, NULL), GEO_ERR_INVALID_ARGUMENT);
    geo_mesh_destroy(m);
    geo_mesh *empty;
    assert_geo_ok(geo_mesh_create(NULL, &empty));
    assert_int_equal(geo_draco_encode(empty, NULL, &data, &size, NULL), GEO_ERR_INVALID_DATA);
    geo_mesh_destroy(empty);
}

static long file_size(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (long)st.st_size : -1;
}

static void *slurp(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    void *data = malloc(n ? (size_t)n : 1);
    assert_non_null(data);
    assert_int_equal(fread(data, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    *size = (size_t)n;
    return data;
}

/* Same library, same settings, same input: same bytes as draco_encoder. */
static void compare_with_encoder(const char *obj, int qp, int level)
{
    char out[4096], cmd[12288];
    test_tmp_path("draco_encoder.drc", out, sizeof out);
    remove(out);
    snprintf(cmd, sizeof cmd, "draco_encoder -i '%s' -o '%s' -qp %d -cl %d >/dev/null 2>&1", obj, out, qp, level);
    int rc = system(cmd);
    assert_true(WIFEXITED(rc) && WEXITSTATUS(rc) == 0);
    long peer = file_size(out);
    assert_true(peer > 0);

    geo_read_options ro = geo_read_options_default();
    ro.skip_materials = true;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_read(obj, &ro, &m, NULL));
    geo_draco_options o = geo_draco_options_default();
    o.position_bits = qp;
    o.compression_level = level ? level : GEO_DRACO_LEVEL_FASTEST;
    void *data;
    size_t size;
    geo_draco_stats st;
    assert_geo_ok(geo_draco_encode(m, &o, &data, &size, &st));
    print_message("  %s qp %d cl %d: %zu bytes (%.2f bits/vertex), draco_encoder %ld bytes\n", obj, qp, level, size,
                  st.bits_per_vertex, peer);
    assert_int_equal(size, (size_t)peer);
    size_t peer_size;
    void *peer_data = slurp(out, &peer_size);
    assert_memory_equal(data, peer_data, size);
    free(peer_data);
    geo_draco_free(data);
    geo_mesh_destroy(m);
}

static void test_same_as_draco_encoder(void **state)
{
    (void)state;
    char buf[4096];
    if (!geo_draco_available() || system("command -v draco_encoder >/dev/null 2>&1") != 0) {
        print_message("  draco_encoder not installed (Debian package draco): skipped\n");
        skip();
    }
    const char *path = test_shared_data("models/stanford-bunny.obj", buf, sizeof buf);
    if (!path)
        skip();
    compare_with_encoder(path, 11, 7);
    compare_with_encoder(path, 14, 10);
    path = test_shared_data("models/bunny-small.obj", buf, sizeof buf);
    if (path)
        compare_with_encoder(path, 8, 10); /* (level 0 codes vertices in load order, which differs) */
}

/* libdraco takes seconds on some corrupted counts (it allocates and fills
 * what the header declares before noticing the data ends), so the trials
 * below are few; tests/fuzz/fuzz_drc runs the long search. */
static double slowest_decode;

/* Decoding any bytes fails cleanly or gives a mesh that passes the check. */
static void decode_any(const void *data, size_t size, uint32_t *accepted)
{
    geo_mesh *d;
    double t0 = geo_cpu_seconds();
    geo_read_options o = geo_read_options_default();
    o.memory_limit = 64u << 20;
    geo_status s = geo_draco_decode(data, size, "bad.drc", &o, &d);
    double dt = geo_cpu_seconds() - t0;
    if (dt > slowest_decode)
        slowest_decode = dt;
    if (s == GEO_OK) {
        assert_geo_ok(geo_mesh_check(d));
        geo_mesh_destroy(d);
        ++*accepted;
    } else {
        assert_null(d);
        assert_true(strlen(geo_last_error()) > 0);
    }
}

static void test_malformed(void **state)
{
    (void)state;
    if (!geo_draco_available())
        skip();
    geo_mesh *m = make_sphere(12, 24);
    void *data;
    size_t size;
    assert_geo_ok(geo_draco_encode(m, NULL, &data, &size, NULL));
    geo_mesh_destroy(m);
    uint32_t accepted = 0;
    /* every truncation: none of them is a complete file */
    for (size_t n = 0; n < size; n++)
        decode_any(data, n, &accepted);
    assert_int_equal(accepted, 0);
    assert_int_equal(geo_draco_decode(data, 0, "empty.drc", NULL, &m), GEO_ERR_INVALID_DATA);

    uint64_t seed = 9;
    unsigned char *copy = malloc(size);
    assert_non_null(copy);
    for (int trial = 0; trial < 200; trial++) { /* single and multiple bit flips */
        memcpy(copy, data, size);
        int flips = 1 + (int)(splitmix(&seed) % 4);
        for (int f = 0; f < flips; f++) {
            uint64_t bit = splitmix(&seed) % (size * 8);
            copy[bit / 8] ^= (unsigned char)(1u << (bit % 8));
        }
        decode_any(copy, size, &accepted);
    }
    for (int trial = 0; trial < 100; trial++) { /* random bytes after a valid header */
        memcpy(copy, data, size);
        for (size_t i = 16; i < size; i++)
            copy[i] = (unsigned char)splitmix(&seed);
        decode_any(copy, size, &accepted);
        for (size_t i = 0; i < size; i++)
            copy[i] = (unsigned char)splitmix(&seed);
        decode_any(copy, size, &accepted);
    }
    print_message("  %u of 400 corrupted inputs decoded to a valid mesh; slowest decode %.3f s CPU\n", accepted,
                  slowest_decode);
    free(copy);
    geo_draco_free(data);

    /* a header declaring 10^9 faces fails before anything is allocated */
    static const unsigned char huge[] = {'D', 'R', 'A', 'C', 'O', 2, 2, 1, 1, 0, 0, 2,
                                         0x80, 0x80, 0x80, 0x01, 0x80, 0x94, 0xeb, 0xdc, 0x03, 0, 0, 0};
    double t0 = geo_cpu_seconds();
    assert_int_equal(geo_draco_decode(huge, sizeof huge, "huge.drc", NULL, &m), GEO_ERR_LIMIT);
    assert_true(geo_cpu_seconds() - t0 < 0.1);
    assert_non_null(strstr(geo_last_error(), "1000000000 faces"));

    /* through the generic reader */
    static const char junk[] = "DRACO\x02\x02\x01\x01\x00\x00\xff\xff\xff\xff\xff";
    geo_read_options ro = geo_read_options_default();
    ro.format = GEO_FORMAT_DRC;
    assert_int_equal(geo_mesh_read_memory(junk, sizeof junk - 1, "junk.drc", &ro, &m, NULL), GEO_ERR_INVALID_DATA);
}

static void test_read_write_through_io(void **state)
{
    (void)state;
    char path[4096];
    test_tmp_path("io_sphere.drc", path, sizeof path);
    geo_mesh *m = make_sphere(8, 16);
    geo_status s = geo_mesh_write(path, m, NULL);
    if (!geo_draco_available()) {
        assert_int_equal(s, GEO_ERR_UNSUPPORTED);
        geo_mesh *d;
        assert_int_equal(geo_mesh_read_memory("DRACO", 5, "x.drc", NULL, &d, NULL), GEO_ERR_UNSUPPORTED);
        void *data;
        size_t size;
        assert_int_equal(geo_draco_encode(m, NULL, &data, &size, NULL), GEO_ERR_UNSUPPORTED);
        geo_mesh_destroy(m);
        return;
    }
    assert_geo_ok(s);
    geo_mesh *d;
    geo_read_stats rs;
    assert_geo_ok(geo_mesh_read(path, NULL, &d, &rs));
    assert_int_equal(rs.format, GEO_FORMAT_DRC);
    assert_int_equal(rs.bytes, (uint64_t)file_size(path));
    assert_int_equal(d->face_count, m->face_count);
    assert_int_equal(unmatched(m, d, geo_mesh_diagonal(m) / 2048.0, -1, -1), 0);
    geo_mesh_destroy(d);
    /* the memory limit applies to the whole file */
    geo_read_options ro = geo_read_options_default();
    ro.memory_limit = 16;
    size_t big = 1 << 17;
    char *zeros = calloc(big, 1);
    assert_non_null(zeros);
    ro.format = GEO_FORMAT_DRC;
    assert_int_equal(geo_mesh_read_memory(zeros, big, "big.drc", &ro, &d, NULL), GEO_ERR_LIMIT);
    free(zeros);
    geo_mesh_destroy(m);
}

int main(void)
{
    if (getenv("GEO_TEST_FILTER"))
        cmocka_set_test_filter(getenv("GEO_TEST_FILTER"));
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip_sphere),   cmocka_unit_test(test_round_trip_bunny),
        cmocka_unit_test(test_polygons_fanned),     cmocka_unit_test(test_bad_options),
        cmocka_unit_test(test_same_as_draco_encoder), cmocka_unit_test(test_malformed),
        cmocka_unit_test(test_read_write_through_io),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
