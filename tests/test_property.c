/* Property test: 10^4 seeded random meshes, degenerate on purpose (duplicate
 * and unused vertices, collinear and zero-area faces, repeated and reversed
 * faces, coplanar and overlapping pieces, tiny and huge scales, now and then
 * a non-finite coordinate), and as many polygons with holes, through every
 * algorithm, checked by the invariants of the algorithm fuzz targets
 * (fuzz/algo_harness.h): each call gives GEO_OK with a mesh that passes
 * geo_mesh_check and geo_mesh_validate and keeps its promises (simplify
 * never adds faces, a simple polygon's triangles cover its shoelace area,
 * compare's distances are >= 0 and the same from either side ...), or an
 * error with a message; a non-finite input is never OK. The C++ back ends
 * (CGAL, OpenMesh, OpenSubdiv) are slow next to the rest and run on every
 * PEER_EVERY-th case only. Deterministic: a fixed seed, and every case
 * seeded by its index, so a failure names the case that reproduces it
 * (GEO_PROPERTY_CASE=N runs that case alone, GEO_PROPERTY_GROUP=NAME one group). */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fuzz/algo_harness.h"
#include "geo/io.h"

#define CASES 10000u
#ifndef PEER_EVERY
#define PEER_EVERY 16u
#endif
#define SEED 0x67656f70726f70ull /* "geoprop" */

/* The case under test, for the abort handler (an invariant aborts). */
static volatile sig_atomic_t current_case = -1;
static const char *volatile current_group = "";

static void on_abort(int sig)
{
    char text[128];
    int n = snprintf(text, sizeof text, "test_property: %s, case %d broke an invariant\n", current_group,
                     (int)current_case);
    if (n > 0)
        (void)!write(2, text, (size_t)n);
    signal(sig, SIG_DFL);
    raise(sig);
}

static uint64_t next(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static uint32_t below(uint64_t *s, uint32_t n)
{
    return (uint32_t)(next(s) % n);
}

static bool chance(uint64_t *s, uint32_t percent)
{
    return below(s, 100) < percent;
}

static uint32_t add_vertex(geo_mesh *m, float x, float y, float z)
{
    uint32_t v;
    assert_geo_ok(geo_mesh_add_vertex(m, x, y, z, &v));
    return v;
}

/* A star-shaped ring of n points on the integer grid around the origin (so
 * usually simple), counter-clockwise, radius up to r. */
static void star_ring(uint64_t *s, uint32_t n, double r, double *xy)
{
    for (uint32_t i = 0; i < n; i++) {
        double angle = 2 * 3.14159265358979323846 * (i + 0.1 + 0.8 * (next(s) % 1000) / 1000.0) / n;
        double radius = r * (0.3 + 0.7 * (next(s) % 1000) / 1000.0);
        xy[2 * i] = floor(radius * cos(angle));
        xy[2 * i + 1] = floor(radius * sin(angle));
    }
}

/* A planar star polygon as one face in the z = height plane. */
static void add_star_face(uint64_t *s, geo_mesh *m, uint32_t n, float height)
{
    double xy[2 * 16];
    uint32_t corners[16];
    star_ring(s, n, 8, xy);
    for (uint32_t i = 0; i < n; i++)
        corners[i] = add_vertex(m, (float)xy[2 * i], (float)xy[2 * i + 1], height);
    assert_geo_ok(geo_mesh_add_face(m, corners, n));
}

static geo_mesh *small_shape(uint64_t *s)
{
    static const geo_shape_kind kinds[] = {GEO_SHAPE_BOX,  GEO_SHAPE_ICOSPHERE, GEO_SHAPE_CYLINDER, GEO_SHAPE_SPHERE,
                                           GEO_SHAPE_TORUS, GEO_SHAPE_CONE,     GEO_SHAPE_GRID};
    geo_shape_kind kind = kinds[below(s, sizeof kinds / sizeof kinds[0])];
    geo_shape_options o = geo_shape_options_default();
    o.segments = 3 + below(s, 4);
    o.rings = 2 + below(s, 2);
    o.level = chance(s, 50) ? GEO_SHAPE_LEVEL_ZERO : 1;
    o.seams = chance(s, 30);
    if (kind == GEO_SHAPE_BOX)
        o.segments = 1 + below(s, 2);
    if (kind == GEO_SHAPE_TORUS)
        o.rings = 3;
    if (kind == GEO_SHAPE_GRID)
        o.segments = 2 + below(s, 3);
    geo_mesh *m = NULL;
    assert_geo_ok(geo_shape_create(kind, &o, &m));
    if (chance(s, 50))
        geo_mesh_drop_attributes(m, GEO_ATTR_NORMAL | GEO_ATTR_UV);
    return m;
}

/* A random mesh with degeneracies injected. */
static geo_mesh *random_mesh(uint64_t *s, bool polygons)
{
    geo_mesh *m = NULL;
    uint32_t kind = below(s, 4);
    if (kind == 0) {
        /* a soup on a coarse grid: shared, duplicated and non-manifold everything */
        assert_geo_ok(geo_mesh_create(NULL, &m));
        uint32_t n = 4 + below(s, 28);
        for (uint32_t i = 0; i < n; i++)
            add_vertex(m, (float)below(s, 9) - 4, (float)below(s, 9) - 4, (float)below(s, 9) - 4);
        uint32_t faces = 1 + below(s, 48);
        for (uint32_t f = 0; f < faces; f++) {
            uint32_t corners[6], size = polygons ? 3 + below(s, 4) : 3;
            for (uint32_t c = 0; c < size; c++)
                corners[c] = below(s, n);
            assert_geo_ok(geo_mesh_add_face(m, corners, size));
        }
    } else {
        m = small_shape(s);
        if (kind == 3) {
            /* a second piece, overlapping or touching the first (coplanar faces) */
            geo_mesh *other = small_shape(s);
            float t[3] = {(float)below(s, 3) * 0.5f, (float)below(s, 3) * 0.5f, 0};
            for (uint32_t v = 0; v < other->vertex_count; v++)
                for (int c = 0; c < 3; c++)
                    other->positions[3 * v + c] += t[c];
            assert_geo_ok(geo_mesh_append(m, other));
            geo_mesh_destroy(other);
        }
    }
    if (polygons && chance(s, 50))
        add_star_face(s, m, 4 + below(s, 12), (float)below(s, 3));

    uint32_t n = m->vertex_count;
    uint32_t corners_total = m->face_offsets[m->face_count];
    /* a duplicate vertex taking over some corners (a split, a crack) */
    if (chance(s, 30) && corners_total) {
        uint32_t v = below(s, n);
        uint32_t copy = add_vertex(m, m->positions[3 * v], m->positions[3 * v + 1], m->positions[3 * v + 2]);
        for (uint32_t i = 0; i < corners_total; i++)
            if (m->indices[i] == v && chance(s, 50))
                m->indices[i] = copy;
    }
    /* a vertex moved onto another (zero-area faces) or between two (collinear corners) */
    for (uint32_t k = below(s, 3); k > 0; k--) {
        uint32_t v = below(s, n), a = below(s, n), b = below(s, n);
        bool onto = chance(s, 50);
        for (int c = 0; c < 3; c++)
            m->positions[3 * v + c] =
                onto ? m->positions[3 * a + c] : 0.5f * (m->positions[3 * a + c] + m->positions[3 * b + c]);
    }
    /* zero-area faces: a repeated corner, or three collinear corners */
    if (chance(s, 30)) {
        uint32_t a = below(s, n), b = below(s, n);
        uint32_t f[3] = {a, a, b};
        assert_geo_ok(geo_mesh_add_face(m, f, 3));
    }
    if (chance(s, 20)) {
        uint32_t a = below(s, n), b = below(s, n);
        uint32_t mid = add_vertex(m, 0.5f * (m->positions[3 * a] + m->positions[3 * b]),
                                  0.5f * (m->positions[3 * a + 1] + m->positions[3 * b + 1]),
                                  0.5f * (m->positions[3 * a + 2] + m->positions[3 * b + 2]));
        uint32_t f[3] = {a, mid, b};
        assert_geo_ok(geo_mesh_add_face(m, f, 3));
    }
    /* a repeated face, or one reversed */
    if (chance(s, 20) && m->face_count) {
        uint32_t f = below(s, m->face_count), size = geo_mesh_face_size(m, f), corners[64];
        if (size <= 64) {
            bool reverse = chance(s, 50);
            for (uint32_t c = 0; c < size; c++)
                corners[c] = geo_mesh_face(m, f)[reverse ? size - 1 - c : c];
            assert_geo_ok(geo_mesh_add_face(m, corners, size));
        }
    }
    /* unused vertices */
    for (uint32_t k = chance(s, 30) ? 1 + below(s, 3) : 0; k > 0; k--)
        add_vertex(m, (float)below(s, 9) - 4, (float)below(s, 9) - 4, 100.0f);
    /* flattened: everything coplanar */
    if (chance(s, 10))
        for (uint32_t v = 0; v < m->vertex_count; v++)
            m->positions[3 * v + 2] = 0.0f;
    /* tiny or huge */
    if (chance(s, 25)) {
        static const float scales[] = {1e-30f, 1e-20f, 1e-6f, 1e6f, 1e20f, 1e30f, 1e36f};
        float k = scales[below(s, sizeof scales / sizeof scales[0])];
        for (uint32_t i = 0; i < m->vertex_count * 3; i++)
            m->positions[i] *= k;
    }
    /* rarely, a non-finite coordinate: every algorithm must refuse it */
    if (chance(s, 2)) {
        static const float bad[] = {NAN, INFINITY, -INFINITY};
        m->positions[below(s, m->vertex_count * 3)] = bad[below(s, 3)];
    }
    return m;
}

/* Option bytes for the harness: random, decoded as the fuzz targets do. */
static fz_bytes option_bytes(uint64_t *s, uint8_t *buffer, size_t size)
{
    for (size_t i = 0; i < size; i++)
        buffer[i] = (uint8_t)next(s);
    /* the fuzzer's coordinates: mostly on the grid, few specials, in option axes and eyes */
    for (size_t i = 0; i < size; i++)
        if (buffer[i] >= 240 && chance(s, 90))
            buffer[i] = (uint8_t)(buffer[i] - 128);
    fz_bytes b = {buffer, size, 0};
    return b;
}

/* GEO_PROPERTY_DUMP=DIR writes what is left of a case's bytes, behind the
 * byte that makes the fuzz target take the same branch, as DIR/case-N.TARGET:
 * an input the target (and the regression replay) runs the same way. Only
 * for the branches that take everything from bytes (patches, 2D polygons). */
static void dump_target_input(const char *target, uint8_t branch, const fz_bytes *b)
{
    const char *dir = getenv("GEO_PROPERTY_DUMP");
    if (!dir)
        return;
    char path[4096];
    snprintf(path, sizeof path, "%s/case-%d.%s", dir, (int)current_case, target);
    FILE *f = fopen(path, "wb");
    if (!f)
        return;
    fputc(branch, f);
    fwrite(b->data + b->at, 1, b->size - b->at, f);
    fclose(f);
}

/* And the case's mesh as DIR/case-N-NAME.obj (%.9g keeps every float). */
static void dump_mesh(const char *name, const geo_mesh *m)
{
    const char *dir = getenv("GEO_PROPERTY_DUMP");
    if (!dir)
        return;
    char path[4096];
    snprintf(path, sizeof path, "%s/case-%d-%s.obj", dir, (int)current_case, name);
    (void)geo_mesh_write(path, m, NULL);
}

typedef void (*group_fn)(uint64_t *s, uint32_t c, unsigned flags);

static void run_group(const char *name, group_fn fn)
{
    current_group = name;
    /* GEO_PROPERTY_GROUP=NAME runs that group alone */
    const char *group = getenv("GEO_PROPERTY_GROUP");
    if (group && strcmp(group, name) != 0)
        skip();
    signal(SIGABRT, on_abort);
    /* GEO_PROPERTY_CASE=N runs case N alone (to debug what a failure named) */
    const char *only = getenv("GEO_PROPERTY_CASE");
    uint32_t first = only ? (uint32_t)strtoul(only, NULL, 10) : 0, end = only ? first + 1 : CASES;
    for (uint32_t c = first; c < end; c++) {
        current_case = (sig_atomic_t)c;
        uint64_t s = SEED ^ ((uint64_t)c << 20) ^ (uint64_t)(uintptr_t)strlen(name);
        fn(&s, c, c % PEER_EVERY == 0 ? FZ_PEERS : 0);
    }
    current_case = -1;
    signal(SIGABRT, SIG_DFL);
}

static void group_simplify(uint64_t *s, uint32_t c, unsigned flags)
{
    uint8_t options[64];
    geo_mesh *m = random_mesh(s, c % 4 == 0);
    fz_bytes b = option_bytes(s, options, sizeof options);
    fz_simplify(m, &b, flags);
    geo_mesh_destroy(m);
}

static void group_uv(uint64_t *s, uint32_t c, unsigned flags)
{
    uint8_t options[64];
    geo_mesh *m = random_mesh(s, c % 4 == 0);
    fz_bytes b = option_bytes(s, options, sizeof options);
    fz_uv(m, &b, flags);
    geo_mesh_destroy(m);
}

static void group_csg(uint64_t *s, uint32_t c, unsigned flags)
{
    uint8_t options[96];
    geo_mesh *a = random_mesh(s, c % 4 == 0);
    geo_mesh *b_mesh = random_mesh(s, c % 4 == 0);
    fz_bytes b = option_bytes(s, options, sizeof options);
    fz_csg(a, b_mesh, &b, flags);
    geo_mesh_destroy(b_mesh);
    geo_mesh_destroy(a);
}

/* Polygons: a star outline (simple, so its area is checked) with collinear
 * or repeated points now and then, and star holes inside it; or random bytes
 * decoded as fuzz_triangulate does. Then a mesh's faces. */
static void group_triangulate(uint64_t *s, uint32_t c, unsigned flags)
{
    uint8_t options[160];
    fz_bytes b = option_bytes(s, options, sizeof options);
    if (c % 2 == 0) {
        double xy[2 * 64];
        uint32_t offsets[5] = {0}, rings = 1 + (chance(s, 30) ? below(s, 3) : 0);
        uint32_t n = 3 + below(s, 20);
        star_ring(s, n, 64, xy);
        if (chance(s, 30)) { /* a point on an edge */
            uint32_t i = below(s, n);
            memmove(xy + 2 * (i + 2), xy + 2 * (i + 1), (n - i - 1) * 2 * sizeof *xy);
            const double *p = xy + 2 * i, *q = xy + 2 * ((i + 2) % (n + 1));
            double mx = 0.5 * (p[0] + q[0]), my = 0.5 * (p[1] + q[1]);
            xy[2 * (i + 1)] = mx;
            xy[2 * (i + 1) + 1] = my;
            n++;
        }
        if (chance(s, 10)) /* a repeated point */
            memcpy(xy + 2 * n, xy + 2 * (n - 1), 2 * sizeof *xy), n++;
        offsets[1] = n;
        for (uint32_t r = 1; r < rings; r++) {
            uint32_t h = 3 + below(s, 6);
            double *ring = xy + 2 * offsets[r];
            star_ring(s, h, 6, ring);
            double dx = (double)below(s, 20) - 10, dy = (double)below(s, 20) - 10;
            for (uint32_t i = 0; i < h; i++)
                ring[2 * i] += dx, ring[2 * i + 1] += dy;
            offsets[r + 1] = offsets[r] + h;
        }
        double scale = ldexp(1.0, (int)below(s, 121) - 60);
        for (uint32_t i = 0; i < offsets[rings] * 2; i++)
            xy[i] *= scale;
        geo_polygon2d poly = {xy, offsets, rings};
        fz_triangulate_polygon(&poly, rings == 1 && fz_ring_simple(xy, n), flags);
    } else {
        dump_target_input("triangulate", 1, &b);
        fz_polygon2d(&b, flags);
    }
    geo_mesh *m = random_mesh(s, true);
    fz_mesh_triangulate(m, &b, flags);
    geo_mesh_destroy(m);
}

static void group_surface(uint64_t *s, uint32_t c, unsigned flags)
{
    uint8_t options[512];
    geo_mesh *m = random_mesh(s, c % 4 == 1);
    dump_mesh("surface", m);
    fz_bytes b = option_bytes(s, options, sizeof options);
    fz_normals(m, &b);
    fz_pn(m, &b);
    fz_subdivide(m, &b, flags);
    geo_mesh_destroy(m);
    if (c % 4 == 0) {
        dump_target_input("surface", 3, &b);
        fz_patches(&b);
    }
}

static void test_simplify(void **state)
{
    (void)state;
    run_group("simplify", group_simplify);
}

static void test_uv(void **state)
{
    (void)state;
    run_group("uv", group_uv);
}

static void test_csg(void **state)
{
    (void)state;
    run_group("csg", group_csg);
}

static void test_triangulate(void **state)
{
    (void)state;
    run_group("triangulate", group_triangulate);
}

static void test_surface(void **state)
{
    (void)state;
    run_group("surface", group_surface);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_simplify), cmocka_unit_test(test_uv),      cmocka_unit_test(test_csg),
        cmocka_unit_test(test_triangulate), cmocka_unit_test(test_surface),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
