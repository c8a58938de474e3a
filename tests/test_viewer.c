/* The viewer's GL-free parts: ray picking through the hierarchy (checked
 * against a brute-force pass over every triangle with the library's
 * ray-triangle test), unprojection (against points projected forward), the
 * progressive-mesh reader (round trip through geo_pm_write, and
 * corrupt files refused with file:line), and the bitmap font's coverage. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "font.h"
#include "geo/io.h"
#include "geo/lod.h"
#include "geo/polygon.h"
#include "geo/shapes.h"
#include "geo/vecmath.h"
#include "pick.h"
#include "progressive.h"

static uint64_t splitmix(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double uniform(uint64_t *state)
{
    return (double)(splitmix(state) >> 11) * (1.0 / 9007199254740992.0);
}

/* The nearest hit over every fan triangle, as the reference. */
static bool brute_force(const geo_mesh *m, const double o[3], const double d[3], bool cull, uint32_t *face,
                        double *t_out)
{
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    const double dir[3] = {d[0] / len, d[1] / len, d[2] / len};
    bool found = false;
    double best = INFINITY;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        for (uint32_t i = 1; i + 1 < geo_mesh_face_size(m, f); i++) {
            double v[3][3];
            const uint32_t tri[3] = {c[0], c[i], c[i + 1]};
            for (int k = 0; k < 3; k++)
                for (int j = 0; j < 3; j++)
                    v[k][j] = m->positions[3 * (size_t)tri[k] + (size_t)j];
            if (cull) {
                double e1[3], e2[3];
                for (int j = 0; j < 3; j++) {
                    e1[j] = v[1][j] - v[0][j];
                    e2[j] = v[2][j] - v[0][j];
                }
                double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                               e1[0] * e2[1] - e1[1] * e2[0]};
                if (n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2] >= 0.0)
                    continue;
            }
            double t, u, w;
            if (geo_ray_triangle_intersect(o, dir, v[0], v[1], v[2], &t, &u, &w) && t >= 0.0 && t < best) {
                best = t;
                *face = f;
                found = true;
            }
        }
    }
    *t_out = best;
    return found;
}

/* Random rays aimed at random points of the bounding box agree with the
 * brute-force pass: same hit or miss, same distance, and a position that is
 * the barycentric mix of the reported corners and lies on the ray. */
static void check_rays(const geo_mesh *m, unsigned rays, uint64_t seed)
{
    geo_pick *pick;
    assert_geo_ok(geo_pick_create(m, &pick));
    geo_bounds b;
    geo_mesh_bounds(m, &b);
    uint64_t rng = seed;
    unsigned hits = 0;
    for (unsigned r = 0; r < rays; r++) {
        double o[3], aim[3], d[3];
        for (int k = 0; k < 3; k++) {
            double ext = b.max[k] - b.min[k];
            aim[k] = b.min[k] + uniform(&rng) * ext;
            o[k] = b.center[k] + (uniform(&rng) - 0.5) * 6.0 * b.radius;
            d[k] = aim[k] - o[k];
        }
        bool cull = r % 2 == 1;
        geo_pick_hit hit;
        uint32_t face = 0;
        double t;
        bool want = brute_force(m, o, d, cull, &face, &t);
        bool got = geo_pick_ray(pick, o, d, cull, &hit);
        assert_int_equal(got, want);
        if (!got)
            continue;
        hits++;
        assert_true(fabs(hit.distance - t) <= 1e-9 * (1.0 + t));
        double sum = hit.barycentric[0] + hit.barycentric[1] + hit.barycentric[2];
        assert_true(fabs(sum - 1.0) < 1e-12);
        double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int k = 0; k < 3; k++) {
            double mix = 0.0;
            for (int c = 0; c < 3; c++)
                mix += hit.barycentric[c] * m->positions[3 * (size_t)hit.corners[c] + (size_t)k];
            assert_true(fabs(mix - hit.position[k]) < 1e-9);
            assert_true(fabs(o[k] + hit.distance * d[k] / len - hit.position[k]) < 1e-5 * b.radius);
        }
        /* The triangle belongs to the face reported. */
        const uint32_t *c = geo_mesh_face(m, hit.face);
        bool member = false;
        for (uint32_t i = 1; i + 1 < geo_mesh_face_size(m, hit.face); i++)
            member |= hit.corners[0] == c[0] && hit.corners[1] == c[i] && hit.corners[2] == c[i + 1];
        assert_true(member);
        if (face != hit.face) {
            /* Only a tie (a ray through a shared edge) may name another face. */
            assert_true(fabs(hit.distance - t) <= 1e-9 * (1.0 + t));
        }
    }
    /* Aiming at the box must hit the surface a good part of the time. */
    assert_true(hits > rays / 10);
    geo_pick_destroy(pick);
}

static void test_pick_matches_brute_force_on_a_torus(void **state)
{
    (void)state;
    geo_mesh *m;
    assert_geo_ok(geo_shape_create(GEO_SHAPE_TORUS, NULL, &m));
    check_rays(m, 400, 1);
    geo_mesh_destroy(m);
}

static void test_pick_matches_brute_force_on_a_real_model(void **state)
{
    (void)state;
    char path[4096];
    if (!test_shared_data("models/bunny-small.obj", path, sizeof path))
        skip();
    geo_mesh *m;
    assert_geo_ok(geo_mesh_read(path, NULL, &m, NULL));
    check_rays(m, 150, 2);
    geo_mesh_destroy(m);
}

/* Polygons are fanned: the face id is the polygon's, and a quad's two
 * triangles both report it. Grid-like centroids (many ties on an axis) also
 * exercise the median split's equal keys. */
static void test_pick_polygons_report_their_face(void **state)
{
    (void)state;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    const uint32_t n = 40;
    for (uint32_t y = 0; y <= n; y++)
        for (uint32_t x = 0; x <= n; x++)
            assert_geo_ok(geo_mesh_add_vertex(m, (float)x, (float)y, 0.0f, NULL));
    for (uint32_t y = 0; y < n; y++)
        for (uint32_t x = 0; x < n; x++) {
            const uint32_t q[4] = {y * (n + 1) + x, y * (n + 1) + x + 1, (y + 1) * (n + 1) + x + 1,
                                   (y + 1) * (n + 1) + x};
            assert_geo_ok(geo_mesh_add_face(m, q, 4));
        }
    geo_pick *pick;
    assert_geo_ok(geo_pick_create(m, &pick));
    uint64_t rng = 7;
    for (int i = 0; i < 200; i++) {
        double px = uniform(&rng) * n, py = uniform(&rng) * n;
        const double o[3] = {px, py, 5.0}, d[3] = {0.0, 0.0, -1.0};
        geo_pick_hit hit;
        assert_true(geo_pick_ray(pick, o, d, true, &hit));
        assert_int_equal(hit.face, (uint32_t)floor(py) * n + (uint32_t)floor(px));
        assert_true(fabs(hit.position[0] - px) < 1e-9 && fabs(hit.position[1] - py) < 1e-9);
        assert_true(fabs(hit.distance - 5.0) < 1e-12);
        /* From below the quads face away: culled, and found without culling. */
        const double o2[3] = {px, py, -5.0}, d2[3] = {0.0, 0.0, 1.0};
        assert_false(geo_pick_ray(pick, o2, d2, true, &hit));
        assert_true(geo_pick_ray(pick, o2, d2, false, &hit));
    }
    /* Axis-parallel rays outside the grid, and a zero direction, miss. */
    geo_pick_hit hit;
    const double o[3] = {-1.0, 3.5, 5.0}, d[3] = {0.0, 0.0, -1.0}, zero[3] = {0.0, 0.0, 0.0};
    assert_false(geo_pick_ray(pick, o, d, false, &hit));
    assert_false(geo_pick_ray(pick, o, zero, false, &hit));
    geo_pick_destroy(pick);
    geo_mesh_destroy(m);
}

static void test_pick_empty_mesh(void **state)
{
    (void)state;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    geo_pick *pick;
    assert_geo_ok(geo_pick_create(m, &pick));
    const double o[3] = {0, 0, 1}, d[3] = {0, 0, -1};
    geo_pick_hit hit;
    assert_false(geo_pick_ray(pick, o, d, false, &hit));
    geo_pick_destroy(pick);
    geo_mesh_destroy(m);
}

/* A point projected forward through model-view and projection lands on a
 * pixel; the ray unprojected from that pixel passes through the point. */
static void test_unproject_inverts_the_projection(void **state)
{
    (void)state;
    const double width = 640, height = 480;
    geo_mat4 view = geo_m4_mul(geo_m4_translate(0.3f, -0.2f, -5.0f), geo_m4_rotate(0.7f, 0.3f, 1.0f, 0.2f));
    float f = 1.0f / tanf(0.3f), aspect = (float)(width / height), near = 0.5f, far = 20.0f;
    float proj[16] = {0};
    proj[0] = f / aspect;
    proj[5] = f;
    proj[10] = (far + near) / (near - far);
    proj[11] = -1.0f;
    proj[14] = 2.0f * far * near / (near - far);
    uint64_t rng = 3;
    for (int i = 0; i < 50; i++) {
        double p[3] = {uniform(&rng) * 2 - 1, uniform(&rng) * 2 - 1, uniform(&rng) * 2 - 1};
        double e[4] = {0, 0, 0, 0}, c[4] = {0, 0, 0, 0};
        const double ph[4] = {p[0], p[1], p[2], 1.0};
        for (int r = 0; r < 4; r++)
            for (int k = 0; k < 4; k++)
                e[r] += (double)view.m[k * 4 + r] * ph[k];
        for (int r = 0; r < 4; r++)
            for (int k = 0; k < 4; k++)
                c[r] += (double)proj[k * 4 + r] * e[k];
        double x = (c[0] / c[3] * 0.5 + 0.5) * width, y = (0.5 - c[1] / c[3] * 0.5) * height;
        double o[3], d[3];
        assert_true(geo_pick_unproject(view.m, proj, width, height, x, y, o, d));
        /* Distance from p to the line o + s d. */
        double w[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
        double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        double s = (w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / dd;
        double dist2 = 0.0;
        for (int k = 0; k < 3; k++)
            dist2 += (w[k] - s * d[k]) * (w[k] - s * d[k]);
        assert_true(sqrt(dist2) < 1e-4);
        assert_true(s > 0.0 && s < 1.0); /* between the near and far planes */
    }
    float singular[16] = {0};
    double o[3], d[3];
    assert_false(geo_pick_unproject(view.m, singular, width, height, 1, 1, o, d));
}

/* ---- progressive meshes --------------------------------------------------- */

static void test_progressive_round_trip(void **state)
{
    (void)state;
    geo_mesh *m;
    geo_shape_options so = geo_shape_options_default();
    so.segments = 24;
    assert_geo_ok(geo_shape_create(GEO_SHAPE_SPHERE, &so, &m));
    geo_lod_options lo = geo_lod_options_default();
    lo.target_ratio = 0.1;
    geo_progressive_mesh *pm;
    assert_geo_ok(geo_lod_progressive(m, &lo, &pm, NULL));
    char path[4096];
    test_tmp_path("viewer_round_trip.pm", path, sizeof path);
    assert_geo_ok(geo_pm_write(pm, path));
    assert_true(geo_view_is_progressive(path));
    geo_progressive_mesh *back;
    assert_geo_ok(geo_pm_read(path, NULL, &back));
    assert_int_equal(back->mesh->vertex_count, pm->mesh->vertex_count);
    assert_int_equal(back->mesh->face_count, pm->mesh->face_count);
    assert_int_equal(back->base_vertices, pm->base_vertices);
    assert_memory_equal(back->collapse_to, pm->collapse_to, pm->mesh->vertex_count * sizeof(uint32_t));
    assert_memory_equal(back->face_level, pm->face_level, pm->mesh->face_count * sizeof(uint32_t));
    assert_memory_equal(back->mesh->indices, pm->mesh->indices, pm->mesh->face_count * 3 * sizeof(uint32_t));
    for (size_t i = 0; i < (size_t)pm->mesh->vertex_count * 3; i++)
        assert_true(back->mesh->positions[i] == pm->mesh->positions[i]);
    for (uint32_t n = pm->base_vertices; n <= pm->mesh->vertex_count; n += 17) {
        geo_mesh *a, *b;
        assert_geo_ok(geo_progressive_extract(pm, n, &a));
        assert_geo_ok(geo_progressive_extract(back, n, &b));
        assert_int_equal(a->face_count, b->face_count);
        assert_memory_equal(a->indices, b->indices, (size_t)a->face_count * 3 * sizeof(uint32_t));
        geo_mesh_destroy(a);
        geo_mesh_destroy(b);
    }
    char obj[4096];
    test_tmp_path("viewer_plain.obj", obj, sizeof obj);
    assert_geo_ok(geo_mesh_write(obj, m, NULL));
    assert_false(geo_view_is_progressive(obj));
    geo_progressive_destroy(back);
    geo_progressive_destroy(pm);
    geo_mesh_destroy(m);
}

static void expect_refused(const char *name, const char *text, const char *where)
{
    char path[4096];
    test_tmp_path(name, path, sizeof path);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    geo_progressive_mesh *pm = (geo_progressive_mesh *)&pm;
    geo_status s = geo_pm_read(path, NULL, &pm);
    assert_int_equal(s, GEO_ERR_INVALID_DATA);
    assert_null(pm);
    char want[4200];
    snprintf(want, sizeof want, "%s:%s", name, where);
    if (!strstr(geo_last_error(), want))
        fail_msg("%s: '%s' does not name %s", name, geo_last_error(), want);
}

static void test_progressive_corrupt_files(void **state)
{
    (void)state;
    const char *head = "geopm 1\nvertices 3 base 2 triangles 1\n";
    char text[512];
    expect_refused("pm_signature.pm", "geopx 1\n", "1:");
    expect_refused("pm_counts.pm", "geopm 1\nvertices 3 base two\n", "2:");
    expect_refused("pm_huge.pm", "geopm 1\nvertices 4000000000 base 1 triangles 4000000000\nv 0 0 0 0\n", "2:");
    /* 2^32 + 3 vertices: refused, not read as 3 */
    expect_refused("pm_wrap.pm",
                   "geopm 1\nvertices 4294967299 base 2 triangles 1\nv 0 0 0 0\nv 1 0 0 1\nv 0 1 0 0\nf 0 1 2 3\n", "2:");
    expect_refused("pm_base.pm", "geopm 1\nvertices 1 base 2 triangles 0\nv 0 0 0 0\n", "2:");
    snprintf(text, sizeof text, "%sv 0 0 0 0\nv 1 0 0 1\nv 0 1 0 3\nf 0 1 2 3\n", head);
    expect_refused("pm_forward_collapse.pm", text, "5:");
    snprintf(text, sizeof text, "%sv 0 0 0 0\nv 1 0 0 0\nv 0 1 0 0\nf 0 1 2 3\n", head);
    expect_refused("pm_base_moves.pm", text, "4:");
    snprintf(text, sizeof text, "%sv 0 0 0 0\nv 1 nan 0 1\nv 0 1 0 0\nf 0 1 2 3\n", head);
    expect_refused("pm_nan.pm", text, "4:");
    snprintf(text, sizeof text, "%sv 0 0 0 0\nv 1 0 0 1\nv 0 1 0 0\nf 0 1 3 3\n", head);
    expect_refused("pm_index.pm", text, "6:");
    snprintf(text, sizeof text, "%sv 0 0 0 0\nv 1 0 0 1\nv 0 1 0 0\nf 0 1 2 4\n", head);
    expect_refused("pm_level.pm", text, "6:");
    snprintf(text, sizeof text,
             "geopm 1\nvertices 3 base 2 triangles 2\nv 0 0 0 0\nv 1 0 0 1\nv 0 1 0 0\nf 0 1 2 3\nf 0 2 1 2\n");
    expect_refused("pm_order.pm", text, "7:");
    snprintf(text, sizeof text, "%sv 0 0 0 0\nv 1 0 0 1\n", head);
    expect_refused("pm_truncated.pm", text, "");
    snprintf(text, sizeof text, "%sv 0 0 0 0\nv 1 0 0 1\nv 0 1 0 0\nf 0 1 2 3\nf 0 1 2 3\n", head);
    expect_refused("pm_trailing.pm", text, "7:");
}

/* ---- font ----------------------------------------------------------------- */

static void test_font_covers_printable_ascii(void **state)
{
    (void)state;
    uint64_t seen[GEO_FONT_LAST - GEO_FONT_FIRST + 1];
    for (int c = GEO_FONT_FIRST; c <= GEO_FONT_LAST; c++) {
        uint64_t bits = 0;
        for (int y = 0; y < GEO_FONT_GLYPH_HEIGHT; y++)
            for (int x = 0; x < GEO_FONT_GLYPH_WIDTH; x++)
                if (geo_font_pixel(c, x, y))
                    bits |= 1ull << (y * GEO_FONT_GLYPH_WIDTH + x);
        if (c == ' ')
            assert_true(bits == 0);
        else
            assert_true(bits != 0);
        /* Every glyph is distinct from every other, so no two characters read alike. */
        for (int p = GEO_FONT_FIRST; p < c; p++)
            if (seen[p - GEO_FONT_FIRST] == bits)
                fail_msg("'%c' and '%c' have the same glyph", p, c);
        seen[c - GEO_FONT_FIRST] = bits;
    }
    /* Outside the table: '?', and pixels outside the cell are blank. */
    for (int y = 0; y < GEO_FONT_GLYPH_HEIGHT; y++)
        for (int x = 0; x < GEO_FONT_GLYPH_WIDTH; x++)
            assert_int_equal(geo_font_pixel(200, x, y), geo_font_pixel('?', x, y));
    assert_false(geo_font_pixel('A', -1, 0));
    assert_false(geo_font_pixel('A', GEO_FONT_GLYPH_WIDTH, 0));
    assert_false(geo_font_pixel('A', 0, GEO_FONT_GLYPH_HEIGHT));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pick_matches_brute_force_on_a_torus),
        cmocka_unit_test(test_pick_matches_brute_force_on_a_real_model),
        cmocka_unit_test(test_pick_polygons_report_their_face),
        cmocka_unit_test(test_pick_empty_mesh),
        cmocka_unit_test(test_unproject_inverts_the_projection),
        cmocka_unit_test(test_progressive_round_trip),
        cmocka_unit_test(test_progressive_corrupt_files),
        cmocka_unit_test(test_font_covers_printable_ascii),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
