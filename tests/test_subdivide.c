/* Subdivision: the C implementation against OpenSubdiv (when built in),
 * topology and shape invariants, face-varying UVs, bad input. */
#include "testutil.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geo/opensubdiv.h"
#include "geo/subdivide.h"

static geo_mesh *cube(bool uv_seams)
{
    static const float v[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                  {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
    static const uint32_t f[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    if (!uv_seams) {
        for (int i = 0; i < 8; i++)
            assert_geo_ok(geo_mesh_add_vertex(m, v[i][0], v[i][1], v[i][2], NULL));
        assert_geo_ok(geo_mesh_add_faces(m, &f[0][0], 6, 4));
        return m;
    }
    /* every face its own 4 vertices with a full [0,1]^2 UV square, as an OBJ
     * reader makes them; vertex_origin ties them back to the 8 positions */
    assert_geo_ok(geo_mesh_enable_attributes(m, GEO_ATTR_UV));
    static const float square[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    for (int i = 0; i < 6; i++) {
        uint32_t c[4];
        for (int k = 0; k < 4; k++) {
            const float *p = v[f[i][k]];
            assert_geo_ok(geo_mesh_add_vertex(m, p[0], p[1], p[2], &c[k]));
            m->uvs[c[k] * 2] = square[k][0];
            m->uvs[c[k] * 2 + 1] = square[k][1];
        }
        assert_geo_ok(geo_mesh_add_face(m, c, 4));
    }
    /* allocated at the mesh's capacity, as the mesh frees it */
    m->vertex_origin = malloc((size_t)m->vertex_capacity * sizeof(uint32_t));
    for (int i = 0; i < 6; i++)
        for (int k = 0; k < 4; k++)
            m->vertex_origin[i * 4 + k] = f[i][k];
    return m;
}

static geo_mesh *octahedron(void)
{
    static const float v[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    static const uint32_t f[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                     {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (int i = 0; i < 6; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, v[i][0], v[i][1], v[i][2], NULL));
    assert_geo_ok(geo_mesh_add_faces(m, &f[0][0], 8, 3));
    return m;
}

/* A 3x3 grid of quads in the plane z = 0, bent up along one row. */
static geo_mesh *open_grid(void)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (int y = 0; y <= 3; y++)
        for (int x = 0; x <= 3; x++)
            assert_geo_ok(geo_mesh_add_vertex(m, (float)x, (float)y, y == 2 ? 0.5f : 0.0f, NULL));
    for (int y = 0; y < 3; y++)
        for (int x = 0; x < 3; x++) {
            uint32_t q[4] = {(uint32_t)(y * 4 + x), (uint32_t)(y * 4 + x + 1), (uint32_t)((y + 1) * 4 + x + 1),
                             (uint32_t)((y + 1) * 4 + x)};
            assert_geo_ok(geo_mesh_add_face(m, q, 4));
        }
    return m;
}

static geo_mesh *subdivide(const geo_mesh *m, geo_subdivision_scheme scheme, uint32_t level, bool limit,
                           geo_subdivision_backend backend)
{
    geo_subdivide_options o = geo_subdivide_options_default();
    o.scheme = scheme;
    o.level = level;
    o.limit = limit;
    o.backend = backend;
    geo_mesh *out;
    geo_subdivide_stats st;
    assert_geo_ok(geo_mesh_subdivide(m, &o, &out, &st));
    assert_int_equal(st.faces, out->face_count);
    return out;
}

/* Largest distance from a vertex of a to the nearest vertex of b (both ways). */
static double point_set_distance(const geo_mesh *a, const geo_mesh *b)
{
    double worst = 0;
    for (int pass = 0; pass < 2; pass++) {
        const geo_mesh *x = pass ? b : a, *y = pass ? a : b;
        for (uint32_t i = 0; i < x->vertex_count; i++) {
            double best = 1e300;
            for (uint32_t j = 0; j < y->vertex_count; j++) {
                double d = 0;
                for (int k = 0; k < 3; k++) {
                    double t = (double)x->positions[i * 3 + k] - y->positions[j * 3 + k];
                    d += t * t;
                }
                best = fmin(best, d);
            }
            worst = fmax(worst, sqrt(best));
        }
    }
    return worst;
}

static int cmp_u64(const void *x, const void *y)
{
    uint64_t a = *(const uint64_t *)x, b = *(const uint64_t *)y;
    return a < b ? -1 : a > b;
}

/* Same faces up to vertex numbering: vertices matched by position, each
 * face's corner set hashed, the sorted hash lists compared. */
static bool same_faces(const geo_mesh *a, const geo_mesh *b)
{
    uint32_t *map = malloc(a->vertex_count * sizeof *map);
    for (uint32_t i = 0; i < a->vertex_count; i++) {
        double best = 1e300;
        for (uint32_t j = 0; j < b->vertex_count; j++) {
            double d = 0;
            for (int k = 0; k < 3; k++) {
                double t = (double)a->positions[i * 3 + k] - b->positions[j * 3 + k];
                d += t * t;
            }
            if (d < best) {
                best = d;
                map[i] = j;
            }
        }
    }
    uint64_t *ka = malloc(a->face_count * sizeof *ka), *kb = malloc(b->face_count * sizeof *kb);
    for (int pass = 0; pass < 2; pass++) {
        const geo_mesh *m = pass ? b : a;
        for (uint32_t f = 0; f < m->face_count; f++) {
            uint64_t sum = 0, x = 0;
            for (uint32_t c = m->face_offsets[f]; c < m->face_offsets[f + 1]; c++) {
                uint64_t v = pass ? m->indices[c] : map[m->indices[c]];
                uint64_t h = (v + 1) * 0x9e3779b97f4a7c15ull;
                sum += h;
                x ^= h >> 7;
            }
            (pass ? kb : ka)[f] = sum ^ (x * 31);
        }
    }
    qsort(ka, a->face_count, sizeof *ka, cmp_u64);
    qsort(kb, b->face_count, sizeof *kb, cmp_u64);
    bool same = a->face_count == b->face_count && memcmp(ka, kb, a->face_count * sizeof *ka) == 0;
    free(map);
    free(ka);
    free(kb);
    return same;
}

static void test_topology(void **state)
{
    (void)state;
    geo_mesh *c = cube(false);
    double previous_volume = 8.0;
    for (uint32_t level = 1; level <= 3; level++) {
        geo_mesh *s = subdivide(c, GEO_SUBDIVISION_CATMULL_CLARK, level, false, GEO_SUBDIVISION_BUILTIN);
        uint32_t faces = 6u << (2 * level);
        assert_int_equal(s->face_count, faces);
        assert_int_equal(s->vertex_count, faces + 2); /* V - E + F = 2 with E = 2F for quads */
        geo_mesh_report r;
        assert_geo_ok(geo_mesh_validate(s, &r));
        assert_true(r.closed && r.manifold && r.oriented);
        assert_int_equal(r.euler, 2);
        /* inside the hull, and shrinking towards the sphere-like limit */
        for (uint32_t v = 0; v < s->vertex_count; v++)
            for (int k = 0; k < 3; k++)
                assert_true(fabsf(s->positions[v * 3 + k]) <= 1.0f);
        double vol = geo_mesh_volume(s);
        assert_true(vol > 0 && vol < previous_volume);
        previous_volume = vol;
        geo_mesh_destroy(s);
    }
    geo_mesh_destroy(c);

    geo_mesh *o = octahedron();
    geo_mesh *s = subdivide(o, GEO_SUBDIVISION_LOOP, 3, false, GEO_SUBDIVISION_BUILTIN);
    assert_int_equal(s->face_count, 8 * 64);
    assert_int_equal(s->vertex_count, 8 * 64 / 2 + 2);
    geo_mesh_report r;
    assert_geo_ok(geo_mesh_validate(s, &r));
    assert_true(r.closed && r.manifold && r.oriented);
    geo_mesh_destroy(s);
    /* Loop on quads: fan-triangulated first */
    geo_mesh *cb = cube(false);
    s = subdivide(cb, GEO_SUBDIVISION_LOOP, 1, false, GEO_SUBDIVISION_BUILTIN);
    assert_int_equal(s->face_count, 12 * 4);
    geo_mesh_destroy(s);
    geo_mesh_destroy(cb);
    geo_mesh_destroy(o);
}

/* The C refinement against OpenSubdiv Far: same rules, same points. */
static void test_against_opensubdiv(void **state)
{
    (void)state;
    if (!geo_opensubdiv_available()) {
        print_message("skip: built without OpenSubdiv\n");
        skip();
    }
    geo_mesh *meshes[3] = {cube(false), octahedron(), open_grid()};
    for (int mi = 0; mi < 3; mi++)
        for (int scheme = 0; scheme < 2; scheme++) {
            if (scheme == 0 && mi == 1)
                continue; /* the octahedron is Loop's */
            if (scheme == 1 && mi != 1)
                continue;
            for (uint32_t level = 1; level <= 2; level++)
                for (int limit = 0; limit < 2; limit++) {
                    geo_mesh *a = subdivide(meshes[mi], (geo_subdivision_scheme)scheme, level, limit,
                                            GEO_SUBDIVISION_BUILTIN);
                    geo_mesh *b = subdivide(meshes[mi], (geo_subdivision_scheme)scheme, level, limit,
                                            GEO_SUBDIVISION_OPENSUBDIV);
                    assert_int_equal(a->vertex_count, b->vertex_count);
                    assert_int_equal(a->face_count, b->face_count);
                    double d = point_set_distance(a, b);
                    if (d > 1e-5)
                        fail_msg("mesh %d scheme %d level %u limit %d: C and OpenSubdiv differ by %g", mi, scheme,
                                 level, limit, d);
                    if (limit) { /* C normals come from faces; OpenSubdiv's from limit tangents */
                        assert_non_null(a->normals);
                        assert_non_null(b->normals);
                    }
                    assert_true(same_faces(a, b));
                    geo_mesh_destroy(a);
                    geo_mesh_destroy(b);
                }
        }
    for (int i = 0; i < 3; i++)
        geo_mesh_destroy(meshes[i]);
}

/* Open boundaries: corners pinned, the straight boundary rows stay straight. */
static void test_boundary(void **state)
{
    (void)state;
    geo_mesh *g = open_grid();
    geo_mesh *s = subdivide(g, GEO_SUBDIVISION_CATMULL_CLARK, 2, true, GEO_SUBDIVISION_BUILTIN);
    bool corner[4] = {false, false, false, false};
    for (uint32_t v = 0; v < s->vertex_count; v++) {
        const float *p = s->positions + v * 3;
        assert_true(p[0] >= 0 && p[0] <= 3 && p[1] >= 0 && p[1] <= 3);
        if (p[1] == 0)
            assert_true(p[2] == 0); /* the y = 0 boundary row is flat */
        for (int k = 0; k < 4; k++)
            if (p[0] == (float)(3 * (k & 1)) && p[1] == (float)(3 * (k >> 1)))
                corner[k] = true;
    }
    for (int k = 0; k < 4; k++)
        assert_true(corner[k]);
    geo_mesh_report r;
    assert_geo_ok(geo_mesh_validate(s, &r));
    assert_int_equal(r.boundary_edges, 4 * 3 * 4);
    assert_int_equal(r.nonmanifold_edges, 0);
    geo_mesh_destroy(s);
    geo_mesh_destroy(g);
}

/* UVs are face-varying: seams split vertices in UV, never the surface. */
static void test_face_varying_uvs(void **state)
{
    (void)state;
    geo_mesh *c = cube(true);
    for (int backend = 1; backend <= 2; backend++) {
        if (backend == 2 && !geo_opensubdiv_available())
            break;
        geo_mesh *s = subdivide(c, GEO_SUBDIVISION_CATMULL_CLARK, 2, false, (geo_subdivision_backend)backend);
        assert_non_null(s->uvs);
        assert_int_equal(s->face_count, 96);
        /* at most 5x5 uv grid points per cube face; shared where neighbours agree */
        assert_true(s->vertex_count <= 150 && s->vertex_count > 98);
        for (uint32_t v = 0; v < s->vertex_count; v++) {
            float u = s->uvs[v * 2], w = s->uvs[v * 2 + 1];
            assert_true(u >= 0 && u <= 1 && w >= 0 && w <= 1);
            assert_true(fmodf(u * 4, 1) == 0 && fmodf(w * 4, 1) == 0); /* bilinear: quarter steps */
        }
        /* bilinear face-varying: every refined face is a 1/4 x 1/4 square in uv */
        for (uint32_t f = 0; f < s->face_count; f++) {
            float lo[2] = {2, 2}, hi[2] = {-1, -1};
            for (uint32_t k = 0; k < 4; k++) {
                const float *uv = s->uvs + geo_mesh_face(s, f)[k] * 2;
                for (int d = 0; d < 2; d++) {
                    lo[d] = fminf(lo[d], uv[d]);
                    hi[d] = fmaxf(hi[d], uv[d]);
                }
            }
            assert_true(hi[0] - lo[0] == 0.25f && hi[1] - lo[1] == 0.25f);
        }
        /* welded by position the surface is closed: the seams did not tear it */
        geo_weld_options wo = geo_weld_options_default();
        wo.positions_only = true;
        assert_geo_ok(geo_mesh_weld(s, &wo, NULL, NULL));
        assert_int_equal(s->vertex_count, 98);
        geo_mesh_report r;
        assert_geo_ok(geo_mesh_validate(s, &r));
        assert_true(r.closed);
        geo_mesh_destroy(s);
    }
    geo_mesh_destroy(c);
}

static void test_bad_input(void **state)
{
    (void)state;
    geo_mesh *c = cube(false), *out = NULL;
    geo_subdivide_options o = geo_subdivide_options_default();
    o.level = 0;
    assert_int_equal(geo_mesh_subdivide(c, &o, &out, NULL), GEO_ERR_INVALID_ARGUMENT);
    o.level = 20;
    assert_int_equal(geo_mesh_subdivide(c, &o, &out, NULL), GEO_ERR_LIMIT);
    assert_non_null(strstr(geo_last_error(), "6,597,069,766,656 quads"));
    o.level = 1000;
    assert_int_equal(geo_mesh_subdivide(c, &o, &out, NULL), GEO_ERR_LIMIT);
    assert_null(out);
    o.level = 1;
    o.backend = GEO_SUBDIVISION_OPENSUBDIV;
    if (!geo_opensubdiv_available())
        assert_int_equal(geo_mesh_subdivide(c, &o, &out, NULL), GEO_ERR_UNSUPPORTED);
    o.backend = GEO_SUBDIVISION_BUILTIN;
    c->positions[5] = NAN;
    assert_int_equal(geo_mesh_subdivide(c, &o, &out, NULL), GEO_ERR_INVALID_DATA);
    geo_mesh_destroy(c);
    geo_mesh *empty;
    assert_geo_ok(geo_mesh_create(NULL, &empty));
    assert_int_equal(geo_mesh_subdivide(empty, &o, &out, NULL), GEO_ERR_INVALID_DATA);
    geo_mesh_destroy(empty);
}

/* Scheme and backend names both ways; "catmull-clark" is read as catmark. */
static void test_names(void **state)
{
    (void)state;
    geo_subdivision_scheme s = GEO_SUBDIVISION_LOOP;
    assert_int_equal(geo_subdivision_scheme_from_name("catmull-clark", &s), GEO_OK);
    assert_int_equal(s, GEO_SUBDIVISION_CATMULL_CLARK);
    assert_string_equal(geo_subdivision_scheme_name(s), "catmark");
    assert_int_equal(geo_subdivision_scheme_from_name("loop", &s), GEO_OK);
    assert_int_equal(s, GEO_SUBDIVISION_LOOP);
    assert_int_equal(geo_subdivision_scheme_from_name("doo-sabin", &s), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(s, GEO_SUBDIVISION_LOOP);
    assert_string_equal(geo_last_error(), "unknown scheme 'doo-sabin' (expected catmark or loop)");
    for (int v = GEO_SUBDIVISION_AUTO; v <= GEO_SUBDIVISION_OPENSUBDIV; v++) {
        geo_subdivision_backend back = GEO_SUBDIVISION_AUTO;
        assert_int_equal(geo_subdivision_backend_from_name(geo_subdivision_backend_name((geo_subdivision_backend)v), &back),
                         GEO_OK);
        assert_int_equal(back, v);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_topology),     cmocka_unit_test(test_against_opensubdiv),
        cmocka_unit_test(test_boundary),     cmocka_unit_test(test_face_varying_uvs),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
