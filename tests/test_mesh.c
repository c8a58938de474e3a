/* geo_mesh: storage, building, topology report and processing.
 *
 * Every expectation is derived independently of the code under test: from
 * closed-form counts of hand-built meshes (Euler's formula, perimeters),
 * invariants (area, volume, |det| scaling), or analytic normals. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/vecmath.h"

#if defined(__SANITIZE_ADDRESS__)
#define SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SANITIZED 1
#endif
#endif
#ifndef SANITIZED
#define SANITIZED 0
#endif

static const double PI = 3.14159265358979323846;

/* ---- builders ---------------------------------------------------------- */

/* Unit cube [0,1]^3, faces counter-clockwise seen from outside. */
static geo_mesh *make_cube(bool triangles)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (int i = 0; i < 8; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, (float)(i & 1), (float)((i >> 1) & 1), (float)(i >> 2), NULL));
    static const uint32_t quads[6][4] = {
        {0, 2, 3, 1}, /* z = 0, normal -z */
        {4, 5, 7, 6}, /* z = 1 */
        {0, 1, 5, 4}, /* y = 0 */
        {2, 6, 7, 3}, /* y = 1 */
        {0, 4, 6, 2}, /* x = 0 */
        {1, 3, 7, 5}, /* x = 1 */
    };
    for (int f = 0; f < 6; f++) {
        if (triangles) {
            uint32_t t[6] = {quads[f][0], quads[f][1], quads[f][2], quads[f][0], quads[f][2], quads[f][3]};
            assert_geo_ok(geo_mesh_add_faces(m, t, 2, 3));
        } else {
            assert_geo_ok(geo_mesh_add_face(m, quads[f], 4));
        }
    }
    return m;
}

/* nx x ny quads split into triangles on the unit square, z = 0. */
static geo_mesh *make_grid(uint32_t nx, uint32_t ny)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    uint32_t first;
    assert_geo_ok(geo_mesh_reserve(m, (nx + 1) * (ny + 1), 2 * nx * ny, 6 * nx * ny));
    assert_geo_ok(geo_mesh_add_vertices(m, (nx + 1) * (ny + 1), &first));
    for (uint32_t j = 0; j <= ny; j++)
        for (uint32_t i = 0; i <= nx; i++) {
            float *p = m->positions + ((size_t)j * (nx + 1) + i) * 3;
            p[0] = (float)i / (float)nx;
            p[1] = (float)j / (float)ny;
            p[2] = 0;
        }
    uint32_t *idx = malloc((size_t)nx * ny * 6 * 4);
    assert_non_null(idx);
    size_t k = 0;
    for (uint32_t j = 0; j < ny; j++)
        for (uint32_t i = 0; i < nx; i++) {
            uint32_t a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
            idx[k++] = a, idx[k++] = b, idx[k++] = d;
            idx[k++] = a, idx[k++] = d, idx[k++] = c;
        }
    assert_geo_ok(geo_mesh_add_faces(m, idx, 2 * nx * ny, 3));
    free(idx);
    return m;
}

/* UV sphere of radius r with single pole vertices: closed, genus 0. */
static geo_mesh *make_sphere(uint32_t rings, uint32_t segments, float r)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    assert_geo_ok(geo_mesh_add_vertex(m, 0, 0, r, NULL));
    for (uint32_t i = 1; i < rings; i++) {
        double th = PI * i / rings;
        for (uint32_t j = 0; j < segments; j++) {
            double ph = 2 * PI * j / segments;
            assert_geo_ok(geo_mesh_add_vertex(m, (float)(r * sin(th) * cos(ph)), (float)(r * sin(th) * sin(ph)),
                                              (float)(r * cos(th)), NULL));
        }
    }
    uint32_t south;
    assert_geo_ok(geo_mesh_add_vertex(m, 0, 0, -r, &south));
    for (uint32_t j = 0; j < segments; j++) {
        uint32_t j1 = (j + 1) % segments;
        uint32_t t[3] = {0, 1 + j, 1 + j1};
        assert_geo_ok(geo_mesh_add_face(m, t, 3));
    }
    for (uint32_t i = 0; i + 2 < rings; i++)
        for (uint32_t j = 0; j < segments; j++) {
            uint32_t j1 = (j + 1) % segments;
            uint32_t a = 1 + i * segments + j, b = 1 + i * segments + j1;
            uint32_t c = a + segments, d = b + segments;
            uint32_t t[6] = {a, c, d, a, d, b};
            assert_geo_ok(geo_mesh_add_faces(m, t, 2, 3));
        }
    uint32_t last = 1 + (rings - 2) * segments;
    for (uint32_t j = 0; j < segments; j++) {
        uint32_t j1 = (j + 1) % segments;
        uint32_t t[3] = {south, last + j1, last + j};
        assert_geo_ok(geo_mesh_add_face(m, t, 3));
    }
    return m;
}

/* Closed cylinder (radius 1, z in [0,1]) with fan caps around centre vertices. */
static geo_mesh *make_cylinder(uint32_t segments)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (uint32_t z = 0; z < 2; z++)
        for (uint32_t j = 0; j < segments; j++) {
            double ph = 2 * PI * j / segments;
            assert_geo_ok(geo_mesh_add_vertex(m, (float)cos(ph), (float)sin(ph), (float)z, NULL));
        }
    uint32_t bottom, top;
    assert_geo_ok(geo_mesh_add_vertex(m, 0, 0, 0, &bottom));
    assert_geo_ok(geo_mesh_add_vertex(m, 0, 0, 1, &top));
    for (uint32_t j = 0; j < segments; j++) {
        uint32_t j1 = (j + 1) % segments;
        uint32_t side[6] = {j, j1, segments + j1, j, segments + j1, segments + j};
        assert_geo_ok(geo_mesh_add_faces(m, side, 2, 3));
        uint32_t cap_b[3] = {bottom, j1, j}, cap_t[3] = {top, segments + j, segments + j1};
        assert_geo_ok(geo_mesh_add_face(m, cap_b, 3));
        assert_geo_ok(geo_mesh_add_face(m, cap_t, 3));
    }
    return m;
}

/* Every triangle with its own three vertices. */
static geo_mesh *make_soup(const geo_mesh *src)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    uint32_t ni = src->face_offsets[src->face_count];
    uint32_t first;
    assert_geo_ok(geo_mesh_add_vertices(m, ni, &first));
    uint32_t *idx = malloc((size_t)ni * 4);
    assert_non_null(idx);
    for (uint32_t c = 0; c < ni; c++) {
        memcpy(m->positions + (size_t)c * 3, src->positions + (size_t)src->indices[c] * 3, 12);
        idx[c] = c;
    }
    assert_geo_ok(geo_mesh_add_faces(m, idx, ni / 3, 3));
    free(idx);
    return m;
}

static uint64_t splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

/* Uniform in [-1, 1). */
static double random_signed(uint64_t *state)
{
    return (double)(splitmix64(state) >> 11) / 4503599627370496.0 - 1.0;
}

static geo_mesh_report validate(const geo_mesh *m)
{
    geo_mesh_report r;
    assert_geo_ok(geo_mesh_validate(m, &r));
    return r;
}

static double angle_between(const float *a, const double *b)
{
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double la = sqrt((double)a[0] * a[0] + (double)a[1] * a[1] + (double)a[2] * a[2]);
    double lb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    double c = d / (la * lb);
    return acos(c > 1 ? 1 : c < -1 ? -1 : c);
}

/* ---- storage ----------------------------------------------------------- */

static void test_build_quad(void **state)
{
    (void)state;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (int i = 0; i < 4; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, (float)(i & 1), (float)(i >> 1), 0, NULL));
    uint32_t quad[4] = {0, 1, 3, 2};
    assert_geo_ok(geo_mesh_add_face(m, quad, 4));
    assert_int_equal(m->face_count, 1);
    assert_int_equal(geo_mesh_face_size(m, 0), 4);
    assert_false(geo_mesh_is_triangles(m));
    assert_int_equal(geo_mesh_triangle_count(m), 2);
    assert_float_equal(geo_mesh_area(m), 1.0, 1e-12);
    uint32_t bad[3] = {0, 1, 7};
    assert_int_equal(geo_mesh_add_face(m, bad, 3), GEO_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(geo_last_error(), "out of range"));
    geo_mesh_destroy(m);
}

static void test_copy_and_append(void **state)
{
    (void)state;
    geo_mesh *a = make_cube(false), *b;
    assert_geo_ok(geo_mesh_enable_attributes(a, GEO_ATTR_UV));
    a->uvs[5 * 2] = 0.25f;
    assert_geo_ok(geo_mesh_copy(a, &b));
    assert_int_equal(b->vertex_count, 8);
    assert_int_equal(b->face_count, 6);
    assert_memory_equal(a->positions, b->positions, 8 * 12);
    assert_memory_equal(a->indices, b->indices, 24 * 4);
    assert_true(b->uvs[5 * 2] == 0.25f);
    /* Appending a shifted copy doubles area and volume and makes two components. */
    for (uint32_t v = 0; v < b->vertex_count; v++)
        b->positions[v * 3] += 3.0f;
    assert_geo_ok(geo_mesh_append(a, b));
    assert_int_equal(a->vertex_count, 16);
    assert_float_equal(geo_mesh_area(a), 12.0, 1e-9);
    assert_float_equal(geo_mesh_volume(a), 2.0, 1e-9);
    geo_mesh_report r = validate(a);
    assert_int_equal(r.components, 2);
    assert_int_equal(r.euler, 4);
    assert_int_equal(geo_mesh_append(a, a), GEO_ERR_INVALID_ARGUMENT);
    geo_mesh_destroy(a);
    geo_mesh_destroy(b);
}

static void test_check_rejects_bad_meshes(void **state)
{
    (void)state;
    geo_mesh *m = make_cube(true);
    geo_mesh_report r;
    m->indices[7] = 100;
    assert_int_equal(geo_mesh_validate(m, &r), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "face 2"));
    m->indices[7] = 1;
    m->positions[4] = NAN;
    assert_int_equal(geo_mesh_weld(m, NULL, NULL, NULL), GEO_ERR_INVALID_DATA);
    m->positions[4] = 0;
    /* Offsets that wrap around 2^32 must not pass as monotone. */
    uint32_t saved = m->face_offsets[3];
    m->face_offsets[3] = UINT32_MAX - 1;
    assert_int_equal(geo_mesh_check(m), GEO_ERR_INVALID_DATA);
    m->face_offsets[3] = saved;
    assert_geo_ok(geo_mesh_check(m));
    geo_weld_options wo = geo_weld_options_default();
    wo.epsilon = -1;
    assert_int_equal(geo_mesh_weld(m, &wo, NULL, NULL), GEO_ERR_INVALID_ARGUMENT);
    geo_normal_options no = geo_normal_options_default();
    no.crease_angle_degrees = NAN;
    assert_int_equal(geo_mesh_compute_normals(m, &no), GEO_ERR_INVALID_ARGUMENT);
    float bad[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, INFINITY, 0, 0, 1};
    assert_int_equal(geo_mesh_transform(m, bad), GEO_ERR_INVALID_ARGUMENT);
    assert_true(m->positions[3] == 1.0f); /* untouched */
    geo_mesh_destroy(m);
}

/* ---- validate ---------------------------------------------------------- */

static void test_validate_cube(void **state)
{
    (void)state;
    for (int tri = 0; tri < 2; tri++) {
        geo_mesh *m = make_cube(tri);
        geo_mesh_report r = validate(m);
        assert_int_equal(r.vertices, 8);
        assert_int_equal(r.edges, tri ? 18 : 12);
        assert_int_equal(r.boundary_edges, 0);
        assert_int_equal(r.nonmanifold_edges, 0);
        assert_int_equal(r.inconsistent_edges, 0);
        assert_int_equal(r.nonmanifold_vertices, 0);
        assert_int_equal(r.unreferenced_vertices, 0);
        assert_int_equal(r.degenerate_faces, 0);
        assert_int_equal(r.duplicate_faces, 0);
        assert_int_equal(r.components, 1);
        assert_int_equal(r.euler, 2);
        assert_true(r.closed && r.manifold && r.oriented);
        assert_float_equal(geo_mesh_volume(m), 1.0, 1e-12);
        assert_float_equal(geo_mesh_area(m), 6.0, 1e-12);
        geo_mesh_flip(m);
        assert_float_equal(geo_mesh_volume(m), -1.0, 1e-12);
        r = validate(m);
        assert_true(r.closed && r.oriented);
        /* One face turned over: its 4 (or 3 per triangle) edges disagree. */
        geo_mesh_flip(m);
        uint32_t *c = m->indices + m->face_offsets[0];
        uint32_t n = geo_mesh_face_size(m, 0);
        for (uint32_t i = 0; i < n / 2; i++) {
            uint32_t t = c[i];
            c[i] = c[n - 1 - i];
            c[n - 1 - i] = t;
        }
        r = validate(m);
        assert_int_equal(r.inconsistent_edges, tri ? 3 : 4);
        assert_false(r.oriented);
        assert_true(r.closed);
        geo_mesh_destroy(m);
    }
}

static void test_validate_open_grid(void **state)
{
    (void)state;
    geo_mesh *m = make_grid(7, 5);
    geo_mesh_report r = validate(m);
    assert_int_equal(r.boundary_edges, 2 * (7 + 5));
    /* Interior edges: horizontal 7*4, vertical 6*5, diagonals 35 → total E. */
    assert_int_equal(r.edges, 7 * 6 + 8 * 5 + 35);
    assert_int_equal(r.euler, 1);
    assert_int_equal(r.components, 1);
    assert_false(r.closed);
    assert_true(r.manifold && r.oriented);
    geo_mesh_destroy(m);
}

static void test_validate_book_and_bowtie(void **state)
{
    (void)state;
    /* Three triangles sharing the edge 0-1. */
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    float p[5][3] = {{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {-1, -1, 0}};
    for (int i = 0; i < 5; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, p[i][0], p[i][1], p[i][2], NULL));
    uint32_t book[9] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    assert_geo_ok(geo_mesh_add_faces(m, book, 3, 3));
    geo_mesh_report r = validate(m);
    assert_int_equal(r.nonmanifold_edges, 1);
    assert_int_equal(r.boundary_edges, 6);
    assert_int_equal(r.edges, 7);
    assert_int_equal(r.nonmanifold_vertices, 2);
    assert_false(r.manifold);
    assert_false(r.closed);
    assert_int_equal(r.components, 1);
    assert_int_equal(r.euler, 5 - 7 + 3);
    geo_mesh_destroy(m);

    /* Two triangles touching only at vertex 0. */
    assert_geo_ok(geo_mesh_create(NULL, &m));
    float q[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
    for (int i = 0; i < 5; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, q[i][0], q[i][1], q[i][2], NULL));
    uint32_t bow[6] = {0, 1, 2, 0, 3, 4};
    assert_geo_ok(geo_mesh_add_faces(m, bow, 2, 3));
    r = validate(m);
    assert_int_equal(r.nonmanifold_vertices, 1);
    assert_int_equal(r.nonmanifold_edges, 0);
    assert_int_equal(r.boundary_edges, 6);
    assert_int_equal(r.components, 1);
    assert_false(r.manifold);
    geo_mesh_destroy(m);

    /* Two cones sharing an apex (closed surfaces pinched at one vertex). */
    geo_mesh *a = make_cube(true), *b = make_cube(true);
    for (uint32_t v = 0; v < 8; v++)
        b->positions[v * 3] -= 1.0f, b->positions[v * 3 + 1] -= 1.0f, b->positions[v * 3 + 2] -= 1.0f;
    assert_geo_ok(geo_mesh_append(a, b));
    geo_weld_stats ws;
    assert_geo_ok(geo_mesh_weld(a, NULL, NULL, &ws));
    assert_int_equal(ws.vertices_after, 15);
    r = validate(a);
    assert_int_equal(r.nonmanifold_vertices, 1);
    assert_true(r.closed);
    assert_false(r.manifold);
    assert_int_equal(r.components, 1);
    geo_mesh_destroy(a);
    geo_mesh_destroy(b);
}

static void test_validate_degenerate_duplicate_unreferenced(void **state)
{
    (void)state;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    float p[9][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}, {5, 5, 5},
                     {10, 0, 0}, {11, 0, 0}, {10, 1, 0}, {11, 1, 0}};
    for (int i = 0; i < 9; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, p[i][0], p[i][1], p[i][2], NULL));
    uint32_t tris[] = {
        0, 1, 2, /* fine */
        2, 0, 1, /* duplicate of 0 (rotated) */
        0, 2, 1, /* duplicate of 0 (reversed) */
        0, 1, 3, /* collinear: zero area */
        1, 1, 2, /* repeated index */
    };
    assert_geo_ok(geo_mesh_add_faces(m, tris, 5, 3));
    uint32_t quad[4] = {5, 6, 8, 7}, quad_again[4] = {6, 8, 7, 5};
    assert_geo_ok(geo_mesh_add_face(m, quad, 4));
    assert_geo_ok(geo_mesh_add_face(m, quad_again, 4));
    geo_mesh_report r = validate(m);
    assert_int_equal(r.degenerate_faces, 2);
    assert_int_equal(r.duplicate_faces, 3);
    assert_int_equal(r.unreferenced_vertices, 1);
    assert_int_equal(r.components, 2);

    uint32_t remap[9];
    assert_geo_ok(geo_mesh_remove_unreferenced(m, remap));
    assert_int_equal(m->vertex_count, 8);
    assert_int_equal(remap[4], UINT32_MAX);
    assert_int_equal(remap[5], 4);
    assert_true(m->positions[4 * 3] == 10.0f);
    r = validate(m);
    assert_int_equal(r.unreferenced_vertices, 0);
    assert_float_equal(geo_mesh_area(m), 0.5 * 3 + 2.0, 1e-12);
    geo_mesh_destroy(m);
}

/* ---- triangulate ------------------------------------------------------- */

static void test_triangulate_fan(void **state)
{
    (void)state;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    /* A regular hexagon, a triangle and a square, in two groups, with materials. */
    for (int i = 0; i < 6; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, (float)cos(i * PI / 3), (float)sin(i * PI / 3), 0, NULL));
    for (int i = 0; i < 4; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, 5.0f + (float)(i & 1), (float)(i >> 1), 0, NULL));
    geo_material mat;
    geo_material_init(&mat);
    mat.name = "red";
    uint32_t red, blue;
    assert_geo_ok(geo_mesh_add_material(m, &mat, &red));
    mat.name = "blue";
    assert_geo_ok(geo_mesh_add_material(m, &mat, &blue));
    assert_geo_ok(geo_mesh_begin_group(m, "first"));
    uint32_t hex[6] = {0, 1, 2, 3, 4, 5}, tri[3] = {6, 7, 8}, sq[4] = {6, 7, 9, 8};
    assert_geo_ok(geo_mesh_add_face(m, hex, 6));
    assert_geo_ok(geo_mesh_add_face(m, tri, 3));
    assert_geo_ok(geo_mesh_begin_group(m, "second"));
    assert_geo_ok(geo_mesh_add_face(m, sq, 4));
    m->face_materials = malloc(m->face_capacity * 4);
    assert_non_null(m->face_materials);
    m->face_materials[0] = red, m->face_materials[1] = blue, m->face_materials[2] = red;
    m->face_smoothing = calloc(m->face_capacity, 4);
    assert_non_null(m->face_smoothing);
    m->face_smoothing[0] = 3, m->face_smoothing[2] = 9;
    double area = geo_mesh_area(m);
    assert_float_equal(area, 3 * sqrt(3) / 2 + 0.5 + 1.0, 1e-6);

    assert_geo_ok(geo_mesh_triangulate_fan(m));
    assert_true(geo_mesh_is_triangles(m));
    assert_int_equal(m->face_count, 4 + 1 + 2);
    assert_float_equal(geo_mesh_area(m), area, 1e-9);
    assert_int_equal(m->groups[0].first_face, 0);
    assert_int_equal(m->groups[0].face_count, 5);
    assert_int_equal(m->groups[1].first_face, 5);
    assert_int_equal(m->groups[1].face_count, 2);
    static const uint32_t want_mat[7] = {0, 0, 0, 0, 1, 0, 0}, want_smooth[7] = {3, 3, 3, 3, 0, 9, 9};
    for (int f = 0; f < 7; f++) {
        assert_int_equal(m->face_materials[f], want_mat[f]);
        assert_int_equal(m->face_smoothing[f], want_smooth[f]);
    }
    /* Every triangle of the hexagon fans from corner 0 and faces +z. */
    float n[7 * 3];
    geo_mesh_face_normals(m, n);
    for (int f = 0; f < 7; f++)
        assert_float_equal(n[f * 3 + 2], 1.0, 1e-6);
    for (int f = 0; f < 4; f++)
        assert_int_equal(geo_mesh_face(m, (uint32_t)f)[0], 0);
    geo_mesh_report r = validate(m);
    assert_int_equal(r.euler, 2); /* two discs */
    /* Adding after triangulation still works (capacities consistent). */
    assert_geo_ok(geo_mesh_add_face(m, sq, 4));
    assert_int_equal(m->face_count, 8);
    geo_mesh_destroy(m);
}

/* ---- weld -------------------------------------------------------------- */

static void test_weld_exact_soup(void **state)
{
    (void)state;
    geo_mesh *sphere = make_sphere(24, 48, 2.0f);
    geo_mesh *soup = make_soup(sphere);
    double area = geo_mesh_area(sphere);
    uint32_t n = soup->vertex_count;
    uint32_t *remap = malloc((size_t)n * 4);
    float *before = malloc((size_t)n * 12);
    assert_non_null(remap);
    assert_non_null(before);
    memcpy(before, soup->positions, (size_t)n * 12);
    geo_weld_stats st;
    assert_geo_ok(geo_mesh_weld(soup, NULL, remap, &st));
    assert_int_equal(st.vertices_before, n);
    assert_int_equal(st.vertices_after, sphere->vertex_count);
    assert_int_equal(soup->vertex_count, sphere->vertex_count);
    assert_int_equal(st.faces_dropped, 0);
    for (uint32_t v = 0; v < n; v++)
        assert_memory_equal(soup->positions + (size_t)remap[v] * 3, before + (size_t)v * 3, 12);
    assert_float_equal(geo_mesh_area(soup), area, 1e-9 * area);
    geo_mesh_report r = validate(soup);
    assert_true(r.closed && r.manifold && r.oriented);
    assert_int_equal(r.euler, 2);
    free(remap);
    free(before);
    geo_mesh_destroy(soup);
    geo_mesh_destroy(sphere);
}

static void test_weld_epsilon_jittered(void **state)
{
    (void)state;
    geo_mesh *sphere = make_sphere(16, 32, 1.0f);
    geo_mesh *soup = make_soup(sphere);
    uint64_t rng = 42;
    const float eps = 1e-4f;
    for (uint32_t i = 0; i < soup->vertex_count * 3; i++)
        soup->positions[i] += (float)(random_signed(&rng) * eps * 0.25);
    /* Exact welding finds (almost) nothing to merge. */
    geo_mesh *copy;
    assert_geo_ok(geo_mesh_copy(soup, &copy));
    geo_weld_stats st;
    assert_geo_ok(geo_mesh_weld(copy, NULL, NULL, &st));
    assert_true(st.vertices_after > sphere->vertex_count * 5);
    geo_mesh_destroy(copy);

    geo_weld_options o = geo_weld_options_default();
    o.epsilon = eps;
    assert_geo_ok(geo_mesh_weld(soup, &o, NULL, &st));
    assert_int_equal(st.vertices_after, sphere->vertex_count);
    assert_int_equal(st.faces_dropped, 0);
    geo_mesh_report r = validate(soup);
    assert_true(r.closed && r.manifold);
    assert_int_equal(r.euler, 2);
    assert_float_equal(geo_mesh_area(soup), geo_mesh_area(sphere), 1e-3);
    geo_mesh_destroy(soup);
    geo_mesh_destroy(sphere);
}

static void test_weld_collapse_and_attributes(void **state)
{
    (void)state;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    /* A sliver whose two corners are 1e-5 apart collapses at eps 1e-4. */
    float p[6][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1e-5f, 0}, {0, 1, 0}, {0, 1, 0}, {0, 2, 0}};
    for (int i = 0; i < 6; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, p[i][0], p[i][1], p[i][2], NULL));
    uint32_t tris[9] = {0, 1, 2, 0, 2, 3, 4, 2, 5};
    assert_geo_ok(geo_mesh_begin_group(m, "sliver"));
    assert_geo_ok(geo_mesh_add_faces(m, tris, 1, 3));
    assert_geo_ok(geo_mesh_begin_group(m, "rest"));
    assert_geo_ok(geo_mesh_add_faces(m, tris + 3, 2, 3));
    uint32_t line[3] = {1, 2, 3};
    assert_geo_ok(geo_mesh_add_line(m, line, 3));
    assert_geo_ok(geo_mesh_add_point(m, 4));
    assert_geo_ok(geo_mesh_enable_attributes(m, GEO_ATTR_UV));
    m->uvs[4 * 2] = 0.5f; /* vertex 4 sits on vertex 3 but with another uv */

    geo_mesh *c;
    assert_geo_ok(geo_mesh_copy(m, &c));
    geo_weld_stats st;
    uint32_t remap[6];
    assert_geo_ok(geo_mesh_weld(c, NULL, remap, &st));
    assert_int_equal(st.vertices_after, 6); /* uv keeps 3 and 4 apart */
    geo_mesh_destroy(c);

    geo_weld_options o = geo_weld_options_default();
    o.positions_only = true;
    assert_geo_ok(geo_mesh_copy(m, &c));
    assert_geo_ok(geo_mesh_weld(c, &o, remap, &st));
    assert_int_equal(st.vertices_after, 5);
    assert_int_equal(remap[4], remap[3]);
    assert_true(c->uvs[remap[3] * 2] == 0.0f); /* the first vertex's uv wins */
    assert_int_equal(c->point_indices[0], remap[3]);
    geo_mesh_destroy(c);

    /* -0 and +0 are the same coordinate. */
    geo_mesh *z;
    assert_geo_ok(geo_mesh_create(NULL, &z));
    assert_geo_ok(geo_mesh_add_vertex(z, -0.0f, 1, 2, NULL));
    assert_geo_ok(geo_mesh_add_vertex(z, 0.0f, 1, 2, NULL));
    assert_geo_ok(geo_mesh_weld(z, NULL, NULL, &st));
    assert_int_equal(st.vertices_after, 1);
    geo_mesh_destroy(z);

    /* An epsilon far below float spacing behaves like the exact weld. */
    geo_mesh *tiny;
    assert_geo_ok(geo_mesh_copy(m, &tiny));
    tiny->positions[0] = 1e30f;
    o.epsilon = 1e-30f;
    o.positions_only = false;
    assert_geo_ok(geo_mesh_weld(tiny, &o, NULL, &st));
    assert_int_equal(st.vertices_after, 6);
    geo_mesh_destroy(tiny);

    o.epsilon = 1e-4f;
    assert_geo_ok(geo_mesh_weld(m, &o, remap, &st));
    assert_int_equal(st.vertices_after, 5);
    assert_int_equal(remap[2], remap[1]);
    assert_int_equal(st.faces_dropped, 1);
    assert_int_equal(m->face_count, 2);
    assert_int_equal(m->groups[0].first_face, 0);
    assert_int_equal(m->groups[0].face_count, 0);
    assert_int_equal(m->groups[1].first_face, 0);
    assert_int_equal(m->groups[1].face_count, 2);
    assert_int_equal(m->line_count, 1);
    assert_int_equal(m->line_offsets[1] - m->line_offsets[0], 2); /* 1,2 merged */
    geo_mesh_report r = validate(m);
    assert_int_equal(r.degenerate_faces, 0);
    geo_mesh_destroy(m);
}

/* ---- normals ----------------------------------------------------------- */

static void test_normals_sphere_analytic(void **state)
{
    (void)state;
    static const geo_normal_weight weights[3] = {GEO_NORMAL_WEIGHT_AREA, GEO_NORMAL_WEIGHT_ANGLE,
                                                 GEO_NORMAL_WEIGHT_UNIFORM};
    for (int w = 0; w < 3; w++) {
        geo_mesh *m = make_sphere(96, 192, 3.0f);
        geo_normal_options o = geo_normal_options_default();
        o.weight = weights[w];
        assert_geo_ok(geo_mesh_compute_normals(m, &o));
        assert_int_equal(m->vertex_count, 2 + 95 * 192);
        double worst = 0;
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            const float *p = m->positions + (size_t)v * 3, *n = m->normals + (size_t)v * 3;
            double exact[3] = {p[0], p[1], p[2]};
            double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
            assert_float_equal(len, 1.0, 1e-6);
            double a = angle_between(n, exact);
            if (a > worst)
                worst = a;
        }
        /* Within a quarter of the tessellation step (360/192 degrees). */
        print_message("weight %d: worst normal error %.4f degrees\n", w, worst * 180 / PI);
        assert_true(worst * 180 / PI < 0.25 * 360.0 / 192);
        /* A crease of 30 degrees splits nothing on a smooth sphere. */
        o.crease_angle_degrees = 30;
        assert_geo_ok(geo_mesh_compute_normals(m, &o));
        assert_int_equal(m->vertex_count, 2 + 95 * 192);
        geo_mesh_destroy(m);
    }
}

static void test_normals_cube_crease(void **state)
{
    (void)state;
    geo_mesh *m = make_cube(true);
    geo_normal_options o = geo_normal_options_default();
    o.weight = GEO_NORMAL_WEIGHT_ANGLE;
    assert_geo_ok(geo_mesh_compute_normals(m, &o));
    assert_int_equal(m->vertex_count, 8);
    /* Smooth cube corners: each of the three faces contributes pi/2. */
    for (uint32_t v = 0; v < 8; v++)
        for (int k = 0; k < 3; k++) {
            float want = (m->positions[v * 3 + k] > 0.5f ? 1.0f : -1.0f) / sqrtf(3.0f);
            assert_float_equal(m->normals[v * 3 + k], want, 1e-6);
        }

    static const geo_normal_weight weights[3] = {GEO_NORMAL_WEIGHT_AREA, GEO_NORMAL_WEIGHT_ANGLE,
                                                 GEO_NORMAL_WEIGHT_UNIFORM};
    for (int w = 0; w < 3; w++) {
        geo_mesh_destroy(m);
        m = make_cube(w != 1); /* quads too */
        o.weight = weights[w];
        o.crease_angle_degrees = 30;
        assert_geo_ok(geo_mesh_compute_normals(m, &o));
        assert_int_equal(m->vertex_count, 24);
        float fn[12 * 3];
        geo_mesh_face_normals(m, fn);
        for (uint32_t f = 0; f < m->face_count; f++)
            for (uint32_t i = 0; i < geo_mesh_face_size(m, f); i++) {
                const float *n = m->normals + (size_t)geo_mesh_face(m, f)[i] * 3;
                for (int k = 0; k < 3; k++) {
                    assert_true(n[k] == fn[f * 3 + k]); /* exactly the axis */
                    assert_true(n[k] == 0.0f || n[k] == 1.0f || n[k] == -1.0f);
                }
            }
        geo_mesh_report r = validate(m);
        assert_int_equal(r.components, 6);
        assert_float_equal(geo_mesh_volume(m), 1.0, 1e-12);
    }
    geo_mesh_destroy(m);
}

static void test_normals_cylinder_crease(void **state)
{
    (void)state;
    const uint32_t s = 32;
    geo_mesh *m = make_cylinder(s);
    assert_geo_ok(geo_mesh_enable_attributes(m, GEO_ATTR_UV));
    m->uvs[0] = 0.75f;
    geo_normal_options o = geo_normal_options_default();
    /* Angle weighting: each side corner sees 90 degrees of either adjacent
     * facet, so side normals are exactly radial. */
    o.weight = GEO_NORMAL_WEIGHT_ANGLE;
    o.crease_angle_degrees = 45; /* side facets meet at 11.25 degrees, caps at 90 */
    assert_geo_ok(geo_mesh_compute_normals(m, &o));
    assert_int_equal(m->vertex_count, 2 * s + 2 + 2 * s);
    /* Copies carry the attributes of the vertex they split from. */
    uint32_t copies_of_0 = 0;
    for (uint32_t v = 0; v < m->vertex_count; v++)
        if (m->positions[v * 3] == 1.0f && m->positions[v * 3 + 1] == 0.0f && m->positions[v * 3 + 2] == 0.0f) {
            copies_of_0++;
            assert_true(m->uvs[v * 2] == 0.75f);
        }
    assert_int_equal(copies_of_0, 2);
    /* Cap corners point along z; side corners are radial. */
    for (uint32_t f = 0; f < m->face_count; f++) {
        float fn[3];
        const uint32_t *c = geo_mesh_face(m, f);
        geo_vec3 p0 = geo_v3_load(m->positions + c[0] * 3), p1 = geo_v3_load(m->positions + c[1] * 3),
                 p2 = geo_v3_load(m->positions + c[2] * 3);
        geo_v3_store(geo_v3_normalize(geo_v3_cross(geo_v3_sub(p1, p0), geo_v3_sub(p2, p0))), fn);
        bool cap = fabsf(fn[2]) > 0.9f;
        for (int i = 0; i < 3; i++) {
            const float *p = m->positions + c[i] * 3, *n = m->normals + c[i] * 3;
            if (cap) {
                assert_float_equal(n[2], fn[2], 1e-6);
            } else {
                double radial[3] = {p[0], p[1], 0};
                assert_true(angle_between(n, radial) < 1e-4);
            }
        }
    }
    /* Shape is unchanged and still closed once positions are welded. */
    geo_weld_options wo = geo_weld_options_default();
    wo.positions_only = true;
    geo_weld_stats st;
    assert_geo_ok(geo_mesh_weld(m, &wo, NULL, &st));
    assert_int_equal(st.vertices_after, 2 * s + 2);
    assert_true(validate(m).closed);
    geo_mesh_destroy(m);
}

static void test_normals_seams_share(void **state)
{
    (void)state;
    /* A sphere whose vertices are split at every face (as if by uv seams)
     * still gets smooth normals equal to the welded sphere's. */
    geo_mesh *sphere = make_sphere(12, 24, 1.0f);
    geo_mesh *soup = make_soup(sphere);
    geo_normal_options o = geo_normal_options_default();
    assert_geo_ok(geo_mesh_compute_normals(sphere, &o));
    assert_geo_ok(geo_mesh_compute_normals(soup, &o));
    for (uint32_t c = 0; c < soup->face_offsets[soup->face_count]; c++) {
        const float *a = soup->normals + (size_t)soup->indices[c] * 3;
        const float *b = sphere->normals + (size_t)sphere->indices[c] * 3;
        for (int k = 0; k < 3; k++)
            assert_float_equal(a[k], b[k], 1e-6);
    }
    geo_mesh_destroy(soup);
    geo_mesh_destroy(sphere);
}


static void test_normals_bowtie_and_degenerate(void **state)
{
    (void)state;
    /* Coplanar bow-tie: two fans at vertex 0, each its own sheet. */
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    float q[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
    for (int i = 0; i < 5; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, q[i][0], q[i][1], q[i][2], NULL));
    uint32_t bow[6] = {0, 1, 2, 0, 3, 4};
    assert_geo_ok(geo_mesh_add_faces(m, bow, 2, 3));
    geo_normal_options o = geo_normal_options_default();
    o.crease_angle_degrees = 30;
    assert_geo_ok(geo_mesh_compute_normals(m, &o));
    assert_int_equal(m->vertex_count, 6);
    for (uint32_t v = 0; v < 6; v++)
        assert_true(m->normals[v * 3 + 2] == 1.0f);
    geo_mesh_destroy(m);

    /* A zero-area sliver glued along a cube edge: its corners at the cube's
     * vertices get the real normals there, not (0,0,0). (Its middle vertex
     * touches no face with a normal, so it has none.) */
    m = make_cube(true);
    uint32_t mid;
    assert_geo_ok(geo_mesh_add_vertex(m, 0.5f, 0, 0, &mid));
    uint32_t sliver[3] = {0, mid, 1};
    assert_geo_ok(geo_mesh_add_face(m, sliver, 3));
    assert_geo_ok(geo_mesh_compute_normals(m, &o));
    assert_int_equal(validate(m).degenerate_faces, 1);
    for (uint32_t c = 0; c < m->face_offsets[m->face_count]; c++) {
        if (m->indices[c] == mid)
            continue;
        const float *n = m->normals + (size_t)m->indices[c] * 3;
        assert_float_equal(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.0, 1e-6);
    }
    assert_true(m->normals[mid * 3] == 0 && m->normals[mid * 3 + 1] == 0 && m->normals[mid * 3 + 2] == 0);
    geo_mesh_destroy(m);
}

/* ---- transform --------------------------------------------------------- */

static double det3(const geo_mat4 *t)
{
    const float *m = t->m;
    return (double)m[0] * ((double)m[5] * m[10] - (double)m[9] * m[6]) -
           (double)m[4] * ((double)m[1] * m[10] - (double)m[9] * m[2]) +
           (double)m[8] * ((double)m[1] * m[6] - (double)m[5] * m[2]);
}

static void test_transform(void **state)
{
    (void)state;
    geo_mat4 shear = geo_m4_identity();
    shear.m[4] = 0.7f; /* x += 0.7 y */
    geo_mat4 cases[5] = {
        geo_m4_mul(geo_m4_translate(1, -2, 3), geo_m4_rotate(0.9f, 0.48f, 0.6f, 0.64f)),
        geo_m4_scale(2, 3, 0.5f),
        geo_m4_scale(-1, 1, 1),
        geo_m4_mul(geo_m4_scale(1, -2, 1.5f), shear),
        geo_m4_scale(-1.5f, -1.5f, -1.5f), /* uniform, mirroring: area x 2.25 */
    };
    for (int t = 0; t < 5; t++) {
        /* A sphere with flat (creased) normals: after the transform every
         * vertex normal must still be its faces' normal. */
        geo_mesh *m = make_sphere(8, 12, 1.0f);
        geo_normal_options o = geo_normal_options_default();
        o.crease_angle_degrees = 1;
        assert_geo_ok(geo_mesh_compute_normals(m, &o));
        double volume = geo_mesh_volume(m), area = geo_mesh_area(m);
        assert_true(volume > 0);
        assert_geo_ok(geo_mesh_transform(m, cases[t].m));
        double det = det3(&cases[t]);
        assert_float_equal(geo_mesh_volume(m), volume * fabs(det), 1e-5 * volume * fabs(det));
        if (t == 0 || t == 2)
            assert_float_equal(geo_mesh_area(m), area, 1e-5 * area);
        if (t == 4)
            assert_float_equal(geo_mesh_area(m), area * 2.25, 1e-5 * area);
        float *fn = malloc((size_t)m->face_count * 12);
        assert_non_null(fn);
        geo_mesh_face_normals(m, fn);
        for (uint32_t f = 0; f < m->face_count; f++)
            for (uint32_t i = 0; i < 3; i++) {
                const float *n = m->normals + (size_t)geo_mesh_face(m, f)[i] * 3;
                double want[3] = {fn[f * 3], fn[f * 3 + 1], fn[f * 3 + 2]};
                double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
                assert_float_equal(len, 1.0, 1e-6);
                assert_true(angle_between(n, want) < 1e-3);
            }
        free(fn);
        /* Welded back by position it is still a closed, oriented surface. */
        geo_weld_options wo = geo_weld_options_default();
        wo.positions_only = true;
        assert_geo_ok(geo_mesh_weld(m, &wo, NULL, NULL));
        geo_mesh_report r = validate(m);
        assert_true(r.closed && r.oriented);
        geo_mesh_destroy(m);
    }
}



static void test_bounds(void **state)
{
    (void)state;
    geo_mesh *m = make_sphere(32, 64, 2.0f);
    float shift[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 10, -5, 3, 1};
    assert_geo_ok(geo_mesh_transform(m, shift));
    geo_bounds b;
    geo_mesh_bounds(m, &b);
    assert_float_equal(b.min[0], 8, 1e-5);
    assert_float_equal(b.max[0], 12, 1e-5);
    assert_float_equal(b.min[2], 1, 1e-6);
    assert_float_equal(b.max[2], 5, 1e-6);
    /* Ritter's sphere contains every point and is near the minimal one (r = 2). */
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        const float *p = m->positions + (size_t)v * 3;
        double d2 = 0;
        for (int k = 0; k < 3; k++)
            d2 += ((double)p[k] - b.center[k]) * ((double)p[k] - b.center[k]);
        assert_true(d2 <= (double)b.radius * b.radius);
    }
    assert_true(b.radius >= 2.0f - 1e-5f && b.radius < 2.0f * 1.05f);
    assert_float_equal(geo_mesh_diagonal(m), sqrt(3 * 16.0), 1e-4);
    geo_mesh_destroy(m);
}

/* ---- allocator bookkeeping and empty meshes ---------------------------- */

static void test_allocator_sizes(void **state)
{
    (void)state;
    test_tracking t;
    geo_allocator a = test_tracking_allocator(&t);
    geo_mesh *m, *c;
    assert_geo_ok(geo_mesh_create(&a, &m));
    geo_mesh *cube = make_cube(false);
    assert_geo_ok(geo_mesh_append(m, cube));
    geo_mesh_destroy(cube);
    uint32_t line[3] = {0, 1, 2};
    assert_geo_ok(geo_mesh_add_line(m, line, 3));
    assert_geo_ok(geo_mesh_add_point(m, 7));
    assert_geo_ok(geo_mesh_begin_group(m, "g"));
    geo_material mat;
    geo_material_init(&mat);
    mat.name = "m";
    mat.map_diffuse = "d.png";
    assert_geo_ok(geo_mesh_add_material(m, &mat, NULL));
    assert_geo_ok(geo_mesh_enable_attributes(m, GEO_ATTR_UV | GEO_ATTR_COLOR));
    geo_mesh_report r = validate(m);
    assert_true(r.closed);
    assert_geo_ok(geo_mesh_copy(m, &c));
    float shift[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 2, 0, 0, 1};
    assert_geo_ok(geo_mesh_transform(c, shift));
    assert_geo_ok(geo_mesh_append(c, m));
    assert_geo_ok(geo_mesh_append(c, m));
    assert_geo_ok(geo_mesh_weld(c, NULL, NULL, NULL));
    assert_int_equal(c->vertex_count, 16);
    assert_int_equal(c->line_count, 3);
    assert_int_equal(c->point_count, 3);
    assert_int_equal(c->material_count, 1);
    r = validate(c);
    assert_int_equal(r.duplicate_faces, 6);
    assert_geo_ok(geo_mesh_triangulate_fan(c));
    assert_int_equal(c->face_count, 36);
    geo_normal_options no = geo_normal_options_default();
    no.crease_angle_degrees = 30;
    assert_geo_ok(geo_mesh_compute_normals(c, &no));
    geo_weld_options wo = geo_weld_options_default();
    wo.epsilon = 1e-3f;
    wo.positions_only = true;
    assert_geo_ok(geo_mesh_weld(c, &wo, NULL, NULL));
    assert_geo_ok(geo_mesh_remove_unreferenced(c, NULL));
    float mirror[16] = {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    assert_geo_ok(geo_mesh_transform(c, mirror));
    for (int i = 0; i < 100; i++)
        assert_geo_ok(geo_mesh_add_vertex(c, 0, 0, (float)i, NULL));
    uint32_t before = c->vertex_count;
    assert_geo_ok(geo_mesh_remove_unreferenced(c, NULL));
    assert_int_equal(c->vertex_count, before - 100);
    geo_mesh_clear(c);
    assert_int_equal(c->vertex_count, 0);
    geo_mesh_destroy(c);
    geo_mesh_destroy(m);
    assert_int_equal(t.mismatches, 0);
    assert_int_equal(t.live_bytes, 0);
    assert_int_equal(t.blocks, 0);
}

static void test_empty_meshes(void **state)
{
    (void)state;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    /* No faces to add is a no-op, even with no index array (a triangulator
     * that produced nothing passes exactly that). */
    assert_geo_ok(geo_mesh_add_faces(m, NULL, 0, 3));
    geo_mesh_report r = validate(m);
    assert_int_equal(r.faces, 0);
    assert_int_equal(r.components, 0);
    assert_int_equal(r.euler, 0);
    assert_geo_ok(geo_mesh_weld(m, NULL, NULL, NULL));
    assert_geo_ok(geo_mesh_triangulate_fan(m));
    assert_geo_ok(geo_mesh_compute_normals(m, NULL));
    geo_normal_options no = geo_normal_options_default();
    no.crease_angle_degrees = 60;
    assert_geo_ok(geo_mesh_compute_normals(m, &no));
    assert_geo_ok(geo_mesh_remove_unreferenced(m, NULL));
    float id[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    assert_geo_ok(geo_mesh_transform(m, id));
    geo_mesh_flip(m);
    /* Vertices but no faces: all unreferenced, none referenced. */
    for (int i = 0; i < 3; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, (float)i, 0, 0, NULL));
    r = validate(m);
    assert_int_equal(r.unreferenced_vertices, 3);
    assert_int_equal(r.components, 0);
    assert_geo_ok(geo_mesh_compute_normals(m, &no));
    assert_geo_ok(geo_mesh_weld(m, NULL, NULL, NULL));
    assert_int_equal(m->vertex_count, 3);
    assert_geo_ok(geo_mesh_remove_unreferenced(m, NULL));
    assert_int_equal(m->vertex_count, 0);
    geo_mesh_destroy(m);
}

static void test_transform_projective(void **state)
{
    (void)state;
    geo_mesh *m = make_cube(true);
    /* w = z + 1: the face z = 0 stays, z = 1 halves. */
    float persp[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0, 0, 0, 1};
    assert_geo_ok(geo_mesh_transform(m, persp));
    assert_float_equal(m->positions[7 * 3], 0.5, 1e-7);
    assert_float_equal(m->positions[7 * 3 + 2], 0.5, 1e-7);
    /* w = x: zero for the vertices at x = 0, which must be refused. */
    float bad[16] = {1, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0};
    float before[8 * 3];
    memcpy(before, m->positions, sizeof before);
    assert_int_equal(geo_mesh_transform(m, bad), GEO_ERR_INVALID_ARGUMENT);
    assert_memory_equal(before, m->positions, sizeof before);
    geo_mesh_destroy(m);
}


/* ---- real models -------------------------------------------------------- */

/* A minimal reader for the `v x y z` / `f a b c ...` subset the shared test
 * models use, so these tests do not depend on the OBJ module. */
static geo_mesh *read_plain_obj(const char *path)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    char line[4096];
    while (fgets(line, sizeof line, f)) {
        if (line[0] == 'v' && line[1] == ' ') {
            char *p = line + 2, *end;
            float x = strtof(p, &end);
            float y = strtof(end, &end);
            float z = strtof(end, &end);
            assert_geo_ok(geo_mesh_add_vertex(m, x, y, z, NULL));
        } else if (line[0] == 'f' && line[1] == ' ') {
            uint32_t c[64], n = 0;
            char *p = line + 2;
            for (;;) {
                char *end;
                long v = strtol(p, &end, 10);
                if (end == p)
                    break;
                assert_true(n < 64);
                c[n++] = (uint32_t)(v - 1);
                p = end;
                while (*p && *p != ' ' && *p != '\t')
                    p++;
            }
            assert_geo_ok(geo_mesh_add_face(m, c, n));
        }
    }
    fclose(f);
    return m;
}

static void test_real_models(void **state)
{
    (void)state;
    char buf[1024];
    const char *path = test_shared_data("models/armadillo-26k.obj", buf, sizeof buf);
    if (!path)
        skip();
    geo_mesh *m = read_plain_obj(path);
    assert_int_equal(m->vertex_count, 26002);
    geo_mesh_report r = validate(m);
    /* Closed triangle mesh: every edge has two faces, so E = 3F/2, and the
     * armadillo is a sphere topologically. */
    assert_true(r.closed && r.manifold && r.oriented);
    assert_int_equal(r.edges, 3 * (uint64_t)m->face_count / 2);
    assert_int_equal(r.euler, 2);
    assert_int_equal(r.components, 1);
    assert_true(geo_mesh_volume(m) > 0);
    /* Soup and weld back. */
    geo_mesh *soup = make_soup(m);
    geo_weld_stats st;
    assert_geo_ok(geo_mesh_weld(soup, NULL, NULL, &st));
    assert_int_equal(st.vertices_after, m->vertex_count);
    assert_float_equal(geo_mesh_area(soup), geo_mesh_area(m), 1e-9 * geo_mesh_area(m));
    geo_mesh_destroy(soup);
    geo_mesh_destroy(m);

    path = test_shared_data("models/stanford-bunny.obj", buf, sizeof buf);
    if (!path)
        skip();
    m = read_plain_obj(path);
    r = validate(m);
    /* Open scan: with no non-manifold edge, 2E = 3F + boundary edges. */
    assert_false(r.closed);
    assert_true(r.boundary_edges > 0);
    if (r.nonmanifold_edges == 0)
        assert_int_equal(2 * r.edges, 3 * (uint64_t)m->face_count + r.boundary_edges);
    geo_mesh_destroy(m);

    path = test_shared_data("models/fandisk.obj", buf, sizeof buf);
    if (!path)
        skip();
    m = read_plain_obj(path);
    r = validate(m);
    assert_true(r.closed && r.manifold);
    uint32_t nv = m->vertex_count;
    geo_normal_options o = geo_normal_options_default();
    o.weight = GEO_NORMAL_WEIGHT_ANGLE;
    o.crease_angle_degrees = 40;
    assert_geo_ok(geo_mesh_compute_normals(m, &o));
    assert_true(m->vertex_count > nv); /* the CAD part's feature lines split */
    /* Flat regions stay flat: a corner's normal never leans further from its
     * face than the faces it was averaged with, i.e. well under 90 degrees. */
    float *fn = malloc((size_t)m->face_count * 12);
    assert_non_null(fn);
    geo_mesh_face_normals(m, fn);
    double worst = 0;
    for (uint32_t f = 0; f < m->face_count; f++)
        for (int i = 0; i < 3; i++) {
            double want[3] = {fn[f * 3], fn[f * 3 + 1], fn[f * 3 + 2]};
            double a = angle_between(m->normals + (size_t)geo_mesh_face(m, f)[i] * 3, want);
            if (a > worst)
                worst = a;
        }
    free(fn);
    assert_true(worst < PI / 2);
    /* Welding positions back undoes exactly the splits. */
    geo_weld_options wo = geo_weld_options_default();
    wo.positions_only = true;
    assert_geo_ok(geo_mesh_weld(m, &wo, NULL, &st));
    assert_int_equal(m->vertex_count, nv);
    assert_true(validate(m).closed);
    geo_mesh_destroy(m);
}

/* ---- scale ------------------------------------------------------------- */

static void test_big_grid(void **state)
{
    (void)state;
    /* 1M triangles (a quarter of that under the sanitizers). */
    uint32_t n = SANITIZED ? 354 : 708;
    geo_mesh *m = make_grid(n, n);
    uint64_t tris = (uint64_t)2 * n * n;
    double t0 = geo_cpu_seconds();
    geo_mesh_report r = validate(m);
    double t_validate = geo_cpu_seconds() - t0;
    assert_int_equal(r.boundary_edges, 4 * n);
    assert_int_equal(r.euler, 1);
    assert_int_equal(r.components, 1);
    assert_int_equal(r.faces, tris);

    geo_mesh *soup = make_soup(m);
    t0 = geo_cpu_seconds();
    geo_weld_stats st;
    assert_geo_ok(geo_mesh_weld(soup, NULL, NULL, &st));
    double t_weld = geo_cpu_seconds() - t0;
    assert_int_equal(st.vertices_after, m->vertex_count);
    geo_mesh_destroy(soup);

    soup = make_soup(m);
    geo_weld_options o = geo_weld_options_default();
    o.epsilon = 1e-6f;
    t0 = geo_cpu_seconds();
    assert_geo_ok(geo_mesh_weld(soup, &o, NULL, &st));
    double t_weld_eps = geo_cpu_seconds() - t0;
    assert_int_equal(st.vertices_after, m->vertex_count);
    geo_mesh_destroy(soup);

    geo_normal_options no = geo_normal_options_default();
    no.crease_angle_degrees = 30;
    t0 = geo_cpu_seconds();
    assert_geo_ok(geo_mesh_compute_normals(m, &no));
    double t_normals = geo_cpu_seconds() - t0;
    assert_int_equal(m->vertex_count, (n + 1) * (n + 1));
    print_message("%llu triangles: validate %.3f s, weld exact %.3f s, weld eps %.3f s, normals+crease %.3f s (CPU)\n",
                  (unsigned long long)tris, t_validate, t_weld, t_weld_eps, t_normals);
    if (!SANITIZED) {
        assert_true(t_validate < 1.5); /* a guard against superlinear time, not a benchmark */
        assert_true(t_weld < 1.5);
        assert_true(t_weld_eps < 1.5);
    }
    geo_mesh_destroy(m);
}

/* Every weight name maps back to its value; an unknown one is refused, *out
 * left alone, and the message lists the names that would have worked. */
static void test_normal_weight_names(void **state)
{
    (void)state;
    for (int v = GEO_NORMAL_WEIGHT_AREA; v <= GEO_NORMAL_WEIGHT_UNIFORM; v++) {
        geo_normal_weight back = GEO_NORMAL_WEIGHT_AREA;
        assert_int_equal(geo_normal_weight_from_name(geo_normal_weight_name((geo_normal_weight)v), &back), GEO_OK);
        assert_int_equal(back, v);
    }
    geo_normal_weight w = GEO_NORMAL_WEIGHT_ANGLE;
    assert_int_equal(geo_normal_weight_from_name("mean", &w), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(w, GEO_NORMAL_WEIGHT_ANGLE);
    assert_string_equal(geo_last_error(), "unknown weight 'mean' (expected area, angle or uniform)");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_build_quad),
        cmocka_unit_test(test_copy_and_append),
        cmocka_unit_test(test_check_rejects_bad_meshes),
        cmocka_unit_test(test_validate_cube),
        cmocka_unit_test(test_validate_open_grid),
        cmocka_unit_test(test_validate_book_and_bowtie),
        cmocka_unit_test(test_validate_degenerate_duplicate_unreferenced),
        cmocka_unit_test(test_triangulate_fan),
        cmocka_unit_test(test_weld_exact_soup),
        cmocka_unit_test(test_weld_epsilon_jittered),
        cmocka_unit_test(test_weld_collapse_and_attributes),
        cmocka_unit_test(test_normals_sphere_analytic),
        cmocka_unit_test(test_normals_cube_crease),
        cmocka_unit_test(test_normals_cylinder_crease),
        cmocka_unit_test(test_normals_seams_share),
        cmocka_unit_test(test_normals_bowtie_and_degenerate),
        cmocka_unit_test(test_transform),
        cmocka_unit_test(test_bounds),
        cmocka_unit_test(test_allocator_sizes),
        cmocka_unit_test(test_empty_meshes),
        cmocka_unit_test(test_transform_projective),
        cmocka_unit_test(test_real_models),
        cmocka_unit_test(test_big_grid),
        cmocka_unit_test(test_normal_weight_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
