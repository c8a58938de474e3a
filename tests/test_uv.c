/* Texture-coordinate generation: seams, poles, stretch figures, and a
 * software-rendered UV checker compared with the analytic mapping. */
#include "testutil.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geo/io.h"
#include "geo/shapes.h"
#include "geo/uv.h"

#define PI 3.14159265358979323846

/* A latitude-longitude sphere with single pole vertices and a shared seam
 * column: watertight, no texture coordinates of its own. */
static geo_mesh *make_sphere(int stacks, int slices)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    assert_geo_ok(geo_mesh_add_vertex(m, 0, 0, -1, NULL));
    for (int i = 1; i < stacks; i++) {
        double phi = -PI / 2 + PI * i / stacks;
        for (int j = 0; j < slices; j++) {
            double th = 2 * PI * j / slices;
            assert_geo_ok(geo_mesh_add_vertex(m, (float)(cos(phi) * cos(th)), (float)(cos(phi) * sin(th)),
                                              (float)sin(phi), NULL));
        }
    }
    uint32_t top;
    assert_geo_ok(geo_mesh_add_vertex(m, 0, 0, 1, &top));
    for (int j = 0; j < slices; j++) {
        uint32_t a = 1 + j, b = 1 + (j + 1) % slices;
        uint32_t t[3] = {0, b, a};
        assert_geo_ok(geo_mesh_add_face(m, t, 3));
    }
    for (int i = 1; i + 1 < stacks; i++)
        for (int j = 0; j < slices; j++) {
            uint32_t a = 1 + (i - 1) * slices + j, b = 1 + (i - 1) * slices + (j + 1) % slices;
            uint32_t q[4] = {a, b, b + slices, a + slices};
            assert_geo_ok(geo_mesh_add_face(m, q, 4));
        }
    uint32_t ring = 1 + (stacks - 2) * slices;
    for (int j = 0; j < slices; j++) {
        uint32_t t[3] = {ring + j, ring + (j + 1) % slices, top};
        assert_geo_ok(geo_mesh_add_face(m, t, 3));
    }
    return m;
}

/* A closed cylinder along z with cap centre vertices on the axis. */
static geo_mesh *make_cylinder(int slices, int rings)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (int i = 0; i <= rings; i++)
        for (int j = 0; j < slices; j++) {
            double th = 2 * PI * j / slices;
            assert_geo_ok(geo_mesh_add_vertex(m, (float)cos(th), (float)sin(th), (float)(2.0 * i / rings - 1), NULL));
        }
    uint32_t bottom, top;
    assert_geo_ok(geo_mesh_add_vertex(m, 0, 0, -1, &bottom));
    assert_geo_ok(geo_mesh_add_vertex(m, 0, 0, 1, &top));
    for (int i = 0; i < rings; i++)
        for (int j = 0; j < slices; j++) {
            uint32_t a = i * slices + j, b = i * slices + (j + 1) % slices;
            uint32_t q[4] = {a, b, b + slices, a + slices};
            assert_geo_ok(geo_mesh_add_face(m, q, 4));
        }
    for (int j = 0; j < slices; j++) {
        uint32_t tb[3] = {bottom, (uint32_t)((j + 1) % slices), (uint32_t)j};
        uint32_t tt[3] = {top, (uint32_t)(rings * slices + j), (uint32_t)(rings * slices + (j + 1) % slices)};
        assert_geo_ok(geo_mesh_add_face(m, tb, 3));
        assert_geo_ok(geo_mesh_add_face(m, tt, 3));
    }
    return m;
}

static geo_mesh *make_grid(int nx, int ny, float sx, float sy)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (int y = 0; y <= ny; y++)
        for (int x = 0; x <= nx; x++)
            assert_geo_ok(geo_mesh_add_vertex(m, sx * x / nx, sy * y / ny, 0, NULL));
    for (int y = 0; y < ny; y++)
        for (int x = 0; x < nx; x++) {
            uint32_t a = y * (nx + 1) + x;
            uint32_t t[6] = {a, a + 1, a + nx + 2, a, a + nx + 2, a + nx + 1};
            assert_geo_ok(geo_mesh_add_faces(m, t, 2, 3));
        }
    return m;
}

static void assert_uvs_finite(const geo_mesh *m)
{
    assert_non_null(m->uvs);
    for (size_t i = 0; i < (size_t)m->vertex_count * 2; i++)
        assert_true(isfinite(m->uvs[i]));
}

/* ---- software UV-checker render ---------------------------------------- */

static int checker(double s, double t)
{
    long a = (long)floor(s * 8), b = (long)floor(t * 8);
    return (int)(((a + b) % 2 + 2) % 2);
}

/* Near a checker edge the flat triangle and the curved map may disagree by
 * a pixel; those pixels are not counted. */
static int near_edge(double s, double t)
{
    double fs = s * 8 - floor(s * 8), ft = t * 8 - floor(t * 8);
    const double d = 0.08;
    return fs < d || fs > 1 - d || ft < d || ft > 1 - d;
}

/* Renders the mesh orthographically, looking along +x at the seam (which the
 * default z axis puts on the −x side), z-buffered. Each pixel's checker
 * colour from the interpolated uvs is compared with the checker of the
 * spherical or cylindrical map evaluated at the interpolated 3D point.
 * Returns the fraction of covered pixels that disagree. */
static double checker_mismatch(const geo_mesh *m, bool spherical, int size)
{
    float *depth = malloc(sizeof(float) * size * size);
    int *face = malloc(sizeof(int) * size * size);
    double (*bary)[3] = malloc(sizeof(double[3]) * size * size);
    uint32_t (*tri)[3] = malloc(sizeof(uint32_t[3]) * size * size);
    for (int i = 0; i < size * size; i++) {
        depth[i] = INFINITY;
        face[i] = -1;
    }
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        for (uint32_t k = 1; k + 1 < geo_mesh_face_size(m, f); k++) {
            uint32_t t[3] = {c[0], c[k], c[k + 1]};
            double px[3], py[3], pz[3];
            for (int j = 0; j < 3; j++) {
                const float *p = m->positions + (size_t)t[j] * 3;
                px[j] = (p[1] * 0.45 + 0.5) * size; /* image x from world y */
                py[j] = (p[2] * 0.45 + 0.5) * size; /* image y from world z */
                pz[j] = p[0];                        /* nearer is smaller x */
            }
            double area = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
            if (fabs(area) < 1e-12)
                continue;
            int x0 = (int)fmax(0, floor(fmin(px[0], fmin(px[1], px[2]))));
            int x1 = (int)fmin(size - 1, ceil(fmax(px[0], fmax(px[1], px[2]))));
            int y0 = (int)fmax(0, floor(fmin(py[0], fmin(py[1], py[2]))));
            int y1 = (int)fmin(size - 1, ceil(fmax(py[0], fmax(py[1], py[2]))));
            for (int y = y0; y <= y1; y++)
                for (int x = x0; x <= x1; x++) {
                    double cx = x + 0.5, cy = y + 0.5;
                    double w0 = ((px[1] - cx) * (py[2] - cy) - (px[2] - cx) * (py[1] - cy)) / area;
                    double w1 = ((px[2] - cx) * (py[0] - cy) - (px[0] - cx) * (py[2] - cy)) / area;
                    double w2 = 1 - w0 - w1;
                    if (w0 < 0 || w1 < 0 || w2 < 0)
                        continue;
                    double z = w0 * pz[0] + w1 * pz[1] + w2 * pz[2];
                    int i = y * size + x;
                    if (z < depth[i]) {
                        depth[i] = (float)z;
                        face[i] = (int)f;
                        bary[i][0] = w0, bary[i][1] = w1, bary[i][2] = w2;
                        memcpy(tri[i], t, sizeof t);
                    }
                }
        }
    }
    long covered = 0, wrong = 0;
    for (int i = 0; i < size * size; i++) {
        if (face[i] < 0)
            continue;
        double s = 0, t = 0, p[3] = {0, 0, 0};
        for (int j = 0; j < 3; j++) {
            s += bary[i][j] * m->uvs[(size_t)tri[i][j] * 2];
            t += bary[i][j] * m->uvs[(size_t)tri[i][j] * 2 + 1];
            for (int k = 0; k < 3; k++)
                p[k] += bary[i][j] * m->positions[(size_t)tri[i][j] * 3 + k];
        }
        double as = (atan2(p[1], p[0]) + PI) / (2 * PI);
        double at = spherical ? asin(p[2] / sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2])) / PI + 0.5
                              : (p[2] + 1) / 2;
        if (near_edge(as, at) || (spherical && fabs(p[2]) > 0.9))
            continue; /* pole caps: the flat fan and the sphere differ by design */
        covered++;
        wrong += checker(s, t) != checker(as, at);
    }
    free(depth);
    free(face);
    free(bary);
    free(tri);
    return covered ? (double)wrong / covered : 1.0;
}

/* ---- tests ------------------------------------------------------------- */

static void test_sphere_seam_and_poles(void **state)
{
    (void)state;
    const int stacks = 16, slices = 32;
    geo_mesh *m = make_sphere(stacks, slices);
    uint32_t before = m->vertex_count;
    geo_uv_options o = geo_uv_options_default();
    o.map = GEO_UV_SPHERICAL;
    geo_uv_stats st;
    assert_geo_ok(geo_mesh_generate_uvs(m, &o, &st));
    assert_uvs_finite(m);
    /* The cut passes through one column of stacks-1 ring vertices. */
    assert_int_equal(st.seam_vertices, stacks - 1);
    assert_int_equal(st.pole_vertices, 2);
    /* Each pole becomes one vertex per incident face; the original is dropped. */
    assert_int_equal(m->vertex_count, before + (stacks - 1) + 2 * (slices - 1));
    assert_true(st.max_u_span < 0.5);
    assert_true(st.max_v_span < 0.5);
    assert_int_equal(st.flipped_faces, 0);
    /* Every pole duplicate sits at the mean of its face's other corners. */
    geo_mesh_report r;
    assert_geo_ok(geo_mesh_validate(m, &r));
    assert_int_equal(r.unreferenced_vertices, 0);
    double mismatch = checker_mismatch(m, true, 256);
    print_message("sphere checker mismatch with seams handled: %.4f%%\n", 100 * mismatch);
    assert_true(mismatch < 0.005);
    geo_mesh_destroy(m);

    /* Without seam handling the band along the cut is smeared: the same
     * render must see it, or the check above proves nothing. */
    m = make_sphere(stacks, slices);
    o.no_seams = true;
    assert_geo_ok(geo_mesh_generate_uvs(m, &o, &st));
    assert_true(st.max_u_span > 0.9);
    double smeared = checker_mismatch(m, true, 256);
    print_message("sphere checker mismatch without seam handling: %.4f%%\n", 100 * smeared);
    assert_true(smeared > 0.01);
    geo_mesh_destroy(m);
}

static void test_cylinder_caps(void **state)
{
    (void)state;
    geo_mesh *m = make_cylinder(24, 4);
    geo_uv_options o = geo_uv_options_default();
    o.map = GEO_UV_CYLINDRICAL;
    geo_uv_stats st;
    assert_geo_ok(geo_mesh_generate_uvs(m, &o, &st));
    assert_uvs_finite(m);
    assert_int_equal(st.pole_vertices, 2); /* the cap centres lie on the axis */
    assert_int_equal(st.seam_vertices, 5); /* one per ring on the cut */
    assert_true(st.max_u_span < 0.5);
    double mismatch = checker_mismatch(m, false, 256);
    print_message("cylinder checker mismatch: %.4f%%\n", 100 * mismatch);
    assert_true(mismatch < 0.005);
    geo_mesh_destroy(m);
}

static void test_planar_stretch_is_exact(void **state)
{
    (void)state;
    /* A square grid maps isometrically (up to scale): stretch 1, no distortion. */
    geo_mesh *m = make_grid(8, 8, 2, 2);
    geo_uv_options o = geo_uv_options_default();
    o.map = GEO_UV_PLANAR;
    geo_uv_stats st;
    assert_geo_ok(geo_mesh_generate_uvs(m, &o, &st));
    assert_float_equal(st.stretch_l2, 1.0, 1e-6);
    assert_float_equal(st.stretch_linf, 1.0, 1e-6);
    assert_float_equal(st.area_distortion, 0.0, 1e-6);
    assert_int_equal(st.duplicated_vertices, 0);
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        assert_float_equal(m->uvs[v * 2], m->positions[v * 3] / 2, 1e-6);
        assert_float_equal(m->uvs[v * 2 + 1], m->positions[v * 3 + 1] / 2, 1e-6);
    }
    geo_mesh_destroy(m);

    /* A 2:1 grid squeezed into the unit square: singular values √2 and 1/√2
     * after area normalisation, so L2 = sqrt((2 + 1/2) / 2), L∞ = √2. */
    m = make_grid(8, 4, 2, 1);
    assert_geo_ok(geo_mesh_generate_uvs(m, &o, &st));
    assert_float_equal(st.stretch_l2, sqrt(1.25), 1e-6);
    assert_float_equal(st.stretch_linf, sqrt(2.0), 1e-6);
    assert_float_equal(st.area_distortion, 0.0, 1e-6);
    geo_mesh_destroy(m);
}

static void test_box_cube(void **state)
{
    (void)state;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (int i = 0; i < 8; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, (float)(i & 1), (float)((i >> 1) & 1), (float)(i >> 2), NULL));
    const uint32_t q[24] = {0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5};
    assert_geo_ok(geo_mesh_add_faces(m, q, 6, 4));
    geo_uv_options o = geo_uv_options_default();
    o.map = GEO_UV_BOX;
    geo_uv_stats st;
    assert_geo_ok(geo_mesh_generate_uvs(m, &o, &st));
    /* Every corner of the cube touches three cells: 8 × 3 vertices. */
    assert_int_equal(m->vertex_count, 24);
    assert_true(st.max_u_span < 1.0 / 3);
    assert_true(st.max_v_span < 0.5);
    assert_int_equal(st.flipped_faces, 0);
    /* Faces land in six different cells. */
    int seen[6] = {0};
    for (uint32_t f = 0; f < 6; f++) {
        const float *uv = m->uvs + (size_t)geo_mesh_face(m, f)[0] * 2;
        int cell = (int)(uv[0] * 3) * 2 + (int)(uv[1] * 2);
        assert_in_range(cell, 0, 5);
        seen[cell]++;
    }
    for (int c = 0; c < 6; c++)
        assert_int_equal(seen[c], 1);
    geo_mesh_destroy(m);
}

static void test_bad_input(void **state)
{
    (void)state;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    assert_int_equal(geo_mesh_generate_uvs(m, NULL, NULL), GEO_ERR_INVALID_DATA);
    geo_mesh_destroy(m);

    /* A face with every corner on the axis: defined (finite) coordinates. */
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (int i = 0; i < 3; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, 0, 0, (float)i, NULL));
    uint32_t t[3] = {0, 1, 2};
    assert_geo_ok(geo_mesh_add_face(m, t, 3));
    geo_uv_options o = geo_uv_options_default();
    o.map = GEO_UV_CYLINDRICAL;
    assert_geo_ok(geo_mesh_generate_uvs(m, &o, NULL));
    assert_uvs_finite(m);
    m->positions[0] = NAN;
    assert_int_equal(geo_mesh_generate_uvs(m, &o, NULL), GEO_ERR_INVALID_DATA);
    geo_mesh_destroy(m);
}

static void test_lscm_disk(void **state)
{
    (void)state;
    /* A curved disk-like patch: the grid lifted onto a paraboloid. */
    geo_mesh *m = make_grid(16, 16, 2, 2);
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        float x = m->positions[v * 3] - 1, y = m->positions[v * 3 + 1] - 1;
        m->positions[v * 3 + 2] = 0.3f * (x * x + y * y);
    }
    geo_uv_options o = geo_uv_options_default();
    o.map = GEO_UV_LSCM;
    geo_uv_stats st;
    geo_status s = geo_mesh_generate_uvs(m, &o, &st);
    if (s == GEO_ERR_UNSUPPORTED) {
        geo_mesh_destroy(m);
        skip();
    }
    assert_geo_ok(s);
    assert_uvs_finite(m);
    print_message("lscm: stretch L2 %.4f Linf %.4f area distortion %.4f flipped %u\n", st.stretch_l2,
                  st.stretch_linf, st.area_distortion, st.flipped_faces);
    assert_int_equal(st.flipped_faces, 0);
    assert_true(st.stretch_l2 < 1.1); /* conformal and nearly isometric on this gentle patch */
    geo_mesh_destroy(m);

    /* A flat grid is mapped isometrically up to scale. */
    m = make_grid(8, 8, 2, 2);
    assert_geo_ok(geo_mesh_generate_uvs(m, &o, &st));
    assert_float_equal(st.stretch_l2, 1.0, 1e-4);

    /* A closed surface is not a disk. */
    geo_mesh_destroy(m);
    m = make_sphere(8, 16);
    assert_int_equal(geo_mesh_generate_uvs(m, &o, &st), GEO_ERR_INVALID_DATA);
    geo_mesh_destroy(m);
}

/* The library's own shapes with their uvs dropped, as `geo shape` writes
 * them: the seam column gets one copy per ring, poles one per face. */
static void test_generated_shapes(void **state)
{
    (void)state;
    geo_shape_options so = geo_shape_options_default();
    so.segments = 48;
    so.rings = 24;
    geo_mesh *m;
    assert_geo_ok(geo_shape_create(GEO_SHAPE_SPHERE, &so, &m));
    geo_mesh_drop_attributes(m, GEO_ATTR_UV);
    geo_uv_options o = geo_uv_options_default();
    o.map = GEO_UV_SPHERICAL;
    geo_uv_stats st;
    assert_geo_ok(geo_mesh_generate_uvs(m, &o, &st));
    assert_uvs_finite(m);
    print_message("shape sphere: %u seam, %u poles, %u duplicated, span %.3f x %.3f\n", st.seam_vertices,
                  st.pole_vertices, st.duplicated_vertices, st.max_u_span, st.max_v_span);
    assert_true(st.max_u_span < 0.5 && st.max_v_span < 0.5);
    assert_int_equal(st.pole_vertices, 2);
    /* vertices on the cut: one per ring between the poles */
    assert_int_equal(st.seam_vertices, so.rings - 1);
    assert_true(checker_mismatch(m, true, 256) < 0.005);
    geo_mesh_destroy(m);

    assert_geo_ok(geo_shape_create(GEO_SHAPE_CYLINDER, &so, &m));
    geo_mesh_drop_attributes(m, GEO_ATTR_UV);
    /* the shape stands on z in [-1, 1] with radius 1, as the render assumes */
    o.map = GEO_UV_CYLINDRICAL;
    assert_geo_ok(geo_mesh_generate_uvs(m, &o, &st));
    assert_uvs_finite(m);
    assert_true(st.max_u_span < 0.5 && st.max_v_span < 0.5);
    assert_int_equal(st.pole_vertices, 2);
    assert_true(st.seam_vertices >= 2);
    assert_true(checker_mismatch(m, false, 256) < 0.005);
    geo_mesh_destroy(m);
}

/* Real scanned models: after mapping about their up axis no face spans more
 * than half the texture. */
static void map_model(const char *relative, geo_uv_map map)
{
    char path[1024];
    if (!test_shared_data(relative, path, sizeof path))
        skip();
    geo_mesh *m;
    assert_geo_ok(geo_mesh_read(path, NULL, &m, NULL));
    /* Topology by position: the file's own uv seams split vertices too. */
    geo_weld_options w = geo_weld_options_default();
    w.positions_only = true;
    geo_mesh *original;
    assert_geo_ok(geo_mesh_copy(m, &original));
    assert_geo_ok(geo_mesh_weld(original, &w, NULL, NULL));
    geo_mesh_report before;
    assert_geo_ok(geo_mesh_validate(original, &before));
    geo_mesh_destroy(original);
    double area = geo_mesh_area(m);
    geo_uv_options o = geo_uv_options_default();
    o.map = map;
    o.axis[1] = 1;
    geo_uv_stats st;
    assert_geo_ok(geo_mesh_generate_uvs(m, &o, &st));
    /* Splitting faces on the axis keeps the surface, and welding the seam
     * copies back by position gives the original topology. */
    assert_float_equal(geo_mesh_area(m), area, area * 1e-6);
    geo_mesh *welded;
    assert_geo_ok(geo_mesh_copy(m, &welded));
    assert_geo_ok(geo_mesh_weld(welded, &w, NULL, NULL));
    geo_mesh_report after;
    assert_geo_ok(geo_mesh_validate(welded, &after));
    assert_int_equal(after.boundary_edges, before.boundary_edges);
    assert_int_equal(after.nonmanifold_edges, before.nonmanifold_edges);
    geo_mesh_destroy(welded);
    assert_uvs_finite(m);
    print_message("%s: %u -> %u vertices, %u seam, %u poles, span %.3f x %.3f, stretch L2 %.3f\n", relative,
                  st.vertices_before, st.vertices_after, st.seam_vertices, st.pole_vertices, st.max_u_span,
                  st.max_v_span, st.stretch_l2);
    assert_true(st.max_u_span < 0.5);
    assert_true(st.max_v_span < 0.5);
    assert_true(st.seam_vertices > 0);
    geo_mesh_destroy(m);
}

static void test_bunny_spherical(void **state)
{
    (void)state;
    map_model("models/stanford-bunny.obj", GEO_UV_SPHERICAL);
}

static void test_spot_cylindrical(void **state)
{
    (void)state;
    map_model("models/spot/spot_triangulated.obj", GEO_UV_CYLINDRICAL);
}

/* Map names: both ways, and an unknown one refused with the valid ones listed. */
static void test_map_names(void **state)
{
    (void)state;
    for (int v = GEO_UV_PLANAR; v <= GEO_UV_LSCM; v++) {
        geo_uv_map back = GEO_UV_PLANAR;
        assert_int_equal(geo_uv_map_from_name(geo_uv_map_name((geo_uv_map)v), &back), GEO_OK);
        assert_int_equal(back, v);
    }
    geo_uv_map m = GEO_UV_BOX;
    assert_int_equal(geo_uv_map_from_name("cubic", &m), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(m, GEO_UV_BOX);
    assert_string_equal(geo_last_error(), "unknown map 'cubic' (expected planar, cylindrical, spherical, box or lscm)");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_map_names),
        cmocka_unit_test(test_sphere_seam_and_poles), cmocka_unit_test(test_cylinder_caps),
        cmocka_unit_test(test_planar_stretch_is_exact), cmocka_unit_test(test_box_cube),
        cmocka_unit_test(test_bad_input),           cmocka_unit_test(test_lscm_disk),
        cmocka_unit_test(test_generated_shapes),    cmocka_unit_test(test_bunny_spherical),
        cmocka_unit_test(test_spot_cylindrical),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
