/* Edge-collapse simplification, progressive meshes and mesh comparison. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "geo/compare.h"
#include "geo/io.h"
#include "geo/lod.h"
#include "geo/lod_peer.h"
#include "geo/shapes.h"
#include "geo/uv.h"

/* A flat square grid (open), z = 0. */
static geo_mesh *make_grid(int n)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (int y = 0; y <= n; y++)
        for (int x = 0; x <= n; x++)
            assert_geo_ok(geo_mesh_add_vertex(m, (float)x / n, (float)y / n, 0, NULL));
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            uint32_t a = y * (n + 1) + x;
            uint32_t t[6] = {a, a + 1, a + n + 2, a, a + n + 2, a + n + 1};
            assert_geo_ok(geo_mesh_add_faces(m, t, 2, 3));
        }
    return m;
}

static void test_sphere_keeps_shape_and_topology(void **state)
{
    (void)state;
    geo_mesh *m = test_make_sphere(64, 128);
    geo_mesh_report before;
    assert_geo_ok(geo_mesh_validate(m, &before));
    uint32_t target = m->face_count / 10;
    geo_lod_options o = geo_lod_options_default();
    o.target_triangles = target;
    geo_lod_stats st;
    assert_geo_ok(geo_lod_simplify(m, &o, &st));
    assert_true(m->face_count <= target + 1 && m->face_count + 2 >= target);
    assert_int_equal(st.triangles_out, m->face_count);
    assert_int_equal(st.triangles_target, target);
    geo_mesh_report after;
    assert_geo_ok(geo_mesh_validate(m, &after));
    assert_true(after.closed && after.manifold && after.oriented);
    assert_int_equal(after.euler, before.euler);
    assert_int_equal(after.degenerate_faces, 0);
    /* Every vertex stays near the unit sphere: the quadrics of a sphere's
     * facets have their optimum close to the surface. */
    double worst = 0;
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        const float *p = m->positions + (size_t)v * 3;
        worst = fmax(worst, fabs(sqrt((double)p[0] * p[0] + (double)p[1] * p[1] + (double)p[2] * p[2]) - 1));
    }
    print_message("sphere 10%%: %u faces, worst radial error %.5f, quadric error %.5f\n", m->face_count, worst,
                  st.error);
    assert_true(worst < 0.02);
    geo_mesh_destroy(m);
}

/* The book (§13.8): vertex removal shrinks a convex shape; placing the new
 * vertex by the quadric compensates. */
static void test_collapse_keeps_volume_better_than_vertex_removal(void **state)
{
    (void)state;
    double loss[2];
    for (int mode = 0; mode < 2; mode++) {
        geo_mesh *m = test_make_sphere(48, 96);
        double v0 = geo_mesh_volume(m);
        geo_lod_options o = geo_lod_options_default();
        o.mode = mode ? GEO_LOD_HALFEDGE : GEO_LOD_COLLAPSE;
        o.target_ratio = 0.05;
        assert_geo_ok(geo_lod_simplify(m, &o, NULL));
        loss[mode] = fabs(geo_mesh_volume(m) - v0) / v0;
        geo_mesh_destroy(m);
    }
    print_message("volume change: collapse %.4f%%, vertex removal %.4f%%\n", 100 * loss[0], 100 * loss[1]);
    assert_true(loss[0] < loss[1]);
}

static void test_flat_grid_border(void **state)
{
    (void)state;
    /* A flat open grid simplifies without leaving its plane or its square. */
    geo_mesh *m = make_grid(40);
    double area = geo_mesh_area(m);
    geo_lod_options o = geo_lod_options_default();
    o.target_ratio = 0.05;
    geo_lod_stats st;
    assert_geo_ok(geo_lod_simplify(m, &o, &st));
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        assert_float_equal(m->positions[v * 3 + 2], 0.0, 1e-6);
        for (int k = 0; k < 2; k++)
            assert_true(m->positions[v * 3 + k] >= -1e-6f && m->positions[v * 3 + k] <= 1 + 1e-6f);
    }
    assert_float_equal(geo_mesh_area(m), area, 1e-4);
    /* Locked borders never move. */
    geo_mesh_destroy(m);
    m = make_grid(20);
    o.lock_border = true;
    assert_geo_ok(geo_lod_simplify(m, &o, &st));
    uint32_t on_border = 0;
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        float x = m->positions[v * 3], y = m->positions[v * 3 + 1];
        on_border += x == 0 || y == 0 || x == 1 || y == 1;
    }
    assert_int_equal(on_border, 80); /* all 4 * 20 boundary vertices survive */
    geo_mesh_destroy(m);
}

static void test_levels_and_progressive(void **state)
{
    (void)state;
    geo_mesh *m = test_make_sphere(32, 64);
    const double ratios[3] = {0.5, 0.1, 0.02};
    geo_mesh *out[3];
    geo_lod_stats st[3];
    assert_geo_ok(geo_lod_simplify_levels(m, NULL, ratios, 3, out, st));
    for (int i = 0; i < 3; i++) {
        uint64_t want = (uint64_t)llround(ratios[i] * m->face_count);
        assert_int_equal(st[i].triangles_target, want);
        assert_true(out[i]->face_count <= want + 1);
        if (i)
            assert_true(out[i]->face_count < out[i - 1]->face_count);
        geo_mesh_report r;
        assert_geo_ok(geo_mesh_validate(out[i], &r));
        assert_true(r.closed && r.manifold);
    }
    for (int i = 0; i < 3; i++)
        geo_mesh_destroy(out[i]);

    geo_progressive_mesh *pm;
    geo_lod_options o = geo_lod_options_default();
    o.target_ratio = 0.02;
    assert_geo_ok(geo_lod_progressive(m, &o, &pm, NULL));
    assert_int_equal(pm->mesh->vertex_count, m->vertex_count);
    assert_int_equal(geo_progressive_triangle_count(pm, pm->mesh->vertex_count), m->face_count);
    for (uint32_t v = 0; v < pm->mesh->vertex_count; v++)
        assert_true(pm->collapse_to[v] <= v);
    /* Every level between base and full is a closed manifold, and the full
     * level has exactly the input's area. */
    uint32_t levels[4] = {pm->base_vertices, (pm->base_vertices + pm->mesh->vertex_count) / 2,
                          pm->mesh->vertex_count - 1, pm->mesh->vertex_count};
    for (int i = 0; i < 4; i++) {
        geo_mesh *lv;
        assert_geo_ok(geo_progressive_extract(pm, levels[i], &lv));
        geo_mesh_report r;
        assert_geo_ok(geo_mesh_validate(lv, &r));
        assert_int_equal(r.degenerate_faces, 0);
        assert_true(r.closed && r.manifold);
        if (i == 3)
            assert_float_equal(geo_mesh_area(lv), geo_mesh_area(m), 1e-9 * geo_mesh_area(m));
        geo_mesh_destroy(lv);
    }
    geo_progressive_destroy(pm);
    geo_mesh_destroy(m);
}

static void test_compare_measures_known_distances(void **state)
{
    (void)state;
    /* Two parallel unit squares 0.25 apart: every distance is 0.25. */
    geo_mesh *a = make_grid(4), *b = make_grid(7);
    for (uint32_t v = 0; v < b->vertex_count; v++)
        b->positions[v * 3 + 2] = 0.25f;
    geo_compare_options o = geo_compare_options_default();
    o.samples = 20000;
    geo_compare_stats st;
    assert_geo_ok(geo_mesh_compare(a, b, &o, &st));
    assert_float_equal(st.hausdorff, 0.25, 1e-6);
    assert_float_equal(st.mean, 0.25, 1e-6);
    assert_float_equal(st.rms, 0.25, 1e-6);
    assert_int_equal(st.flips, 0);
    /* Reversed faces on B all count as flipped. */
    geo_mesh_flip(b);
    assert_geo_ok(geo_mesh_compare(a, b, &o, &st));
    assert_int_equal(st.flips, b->face_count);
    geo_mesh_destroy(b);
    /* A sphere against itself scaled by 1.1: vertices lie 0.1 off; the
     * one-sided maximum is within the chord error of 0.1. */
    geo_mesh *s = test_make_sphere(24, 48), *t = test_make_sphere(24, 48);
    for (uint32_t v = 0; v < t->vertex_count * 3; v++)
        t->positions[v] *= 1.1f;
    assert_geo_ok(geo_mesh_compare(s, t, &o, &st));
    assert_true(st.hausdorff >= 0.1 - 1e-6 && st.hausdorff < 0.1 + 0.01);
    geo_mesh_destroy(s);
    geo_mesh_destroy(t);
    geo_mesh_destroy(a);
}

/* The BVH's nearest point against a brute-force scan of every triangle. */
static void test_bvh_nearest_matches_brute_force(void **state)
{
    (void)state;
    geo_mesh *m = test_make_sphere(24, 48);
    geo_mesh_bvh *bvh;
    assert_geo_ok(geo_mesh_bvh_create(m, &bvh));
    uint32_t seed = 12345;
    for (int i = 0; i < 300; i++) {
        float p[3];
        for (int k = 0; k < 3; k++) {
            seed = seed * 1664525u + 1013904223u;
            p[k] = ((float)(seed >> 8) / (float)(1u << 24)) * 3.0f - 1.5f;
        }
        uint32_t tri;
        float closest[3];
        double d = geo_mesh_bvh_nearest(bvh, p, &tri, closest);
        /* Brute force: the closest vertex bounds the distance from above;
         * the BVH must do at least as well, and its point must be on a
         * face at exactly that distance. */
        double best_vertex = INFINITY;
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            const float *q = m->positions + (size_t)v * 3;
            double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
            best_vertex = fmin(best_vertex, sqrt(dx * dx + dy * dy + dz * dz));
        }
        assert_true(d <= best_vertex + 1e-6);
        double dx = closest[0] - p[0], dy = closest[1] - p[1], dz = closest[2] - p[2];
        assert_true(fabs(sqrt(dx * dx + dy * dy + dz * dz) - d) < 1e-5);
        /* The sphere's facets lie within its radius: the distance is close to | |p| - 1 |. */
        double r = sqrt((double)p[0] * p[0] + (double)p[1] * p[1] + (double)p[2] * p[2]);
        assert_true(fabs(d - fabs(r - 1)) < 0.02);
    }
    geo_mesh_bvh_destroy(bvh);
    geo_mesh_destroy(m);
}

/* A thin torus at 2% of its faces: big faces over a thin tube are where
 * folds appear; none may face against the original surface. */
static void test_coarse_torus_has_no_folds(void **state)
{
    (void)state;
    geo_shape_options so = geo_shape_options_default();
    so.segments = 160;
    so.rings = 24;
    so.minor_radius = 0.08f;
    geo_mesh *m;
    assert_geo_ok(geo_shape_create(GEO_SHAPE_TORUS, &so, &m));
    geo_mesh_drop_attributes(m, GEO_ATTR_NORMAL | GEO_ATTR_UV);
    geo_mesh *orig;
    assert_geo_ok(geo_mesh_copy(m, &orig));
    geo_lod_options o = geo_lod_options_default();
    o.target_ratio = 0.02;
    geo_lod_stats st;
    assert_geo_ok(geo_lod_simplify(m, &o, &st));
    geo_compare_stats cs;
    geo_compare_options co = geo_compare_options_default();
    co.samples = 20000;
    assert_geo_ok(geo_mesh_compare(orig, m, &co, &cs));
    print_message("torus 2%%: %u faces, %u flips, hausdorff %.4f, repaired %u\n", m->face_count, cs.flips,
                  cs.hausdorff_rel, st.repaired_folds);
    assert_int_equal(cs.flips, 0);
    assert_true(cs.manifold_b);
    assert_true(cs.hausdorff_rel < 0.1);
    geo_mesh_destroy(orig);
    geo_mesh_destroy(m);
}

/* One mesh of CGAL's data archive, extracted into the test temp dir (NULL
 * when the archive is absent). */
static geo_mesh *load_cgal_mesh(const char *name)
{
    const char *tar = getenv("CGAL_DATA_TAR");
    if (!tar || access(tar, R_OK) != 0)
        return NULL;
    char dir[4096], path[8192], cmd[16384];
    test_tmp_path("cgal", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/data/meshes/%s", dir, name);
    if (access(path, R_OK) != 0) {
        snprintf(cmd, sizeof cmd, "mkdir -p '%s' && tar xzf '%s' -C '%s' 'data/meshes/%s' 2>/dev/null", dir, tar, dir,
                 name);
        if (system(cmd) != 0 || access(path, R_OK) != 0)
            return NULL;
    }
    geo_mesh *m;
    assert_geo_ok(geo_mesh_read(path, NULL, &m, NULL));
    return m;
}

/* A copy of orig simplified to `ratio` with the default options, and its
 * distance from orig measured as geo compare measures it. */
static geo_mesh *simplified_and_compared(const geo_mesh *orig, double ratio, geo_lod_stats *st, geo_compare_stats *cs)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_copy(orig, &m));
    geo_lod_options o = geo_lod_options_default();
    o.target_ratio = ratio;
    assert_geo_ok(geo_lod_simplify(m, &o, st));
    geo_compare_options co = geo_compare_options_default();
    co.samples = 20000;
    assert_geo_ok(geo_mesh_compare(orig, m, &co, cs));
    return m;
}

/* Real meshes whose thin parts (ears, legs, a tail) used to end with faces
 * turned against the source nearest them, or stall short of the target
 * when every collapse left was refused: no face of the result may face
 * against the original (measured as geo compare does), the result stays
 * manifold, close, and reaches the target. Elephant (genus 3) at 1% still
 * ends some faces short, every collapse left refused (most by the link
 * condition), and two folded faces there could be neither swapped nor
 * collapsed: they must still be repaired. */
static void test_real_meshes_have_no_flips(void **state)
{
    (void)state;
    const struct {
        const char *name;
        double ratio, max_hausdorff, over_target; /* how far above the target it may end, as a fraction of it */
    } cases[] = {{"elephant.off", 0.1, 0.03, 0}, {"camel.off", 0.01, 0.06, 0}, {"elephant.off", 0.01, 0.3, 0.5}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        geo_mesh *orig = load_cgal_mesh(cases[i].name);
        if (!orig) {
            skip();
            return;
        }
        geo_lod_stats st;
        geo_compare_stats cs;
        geo_mesh *m = simplified_and_compared(orig, cases[i].ratio, &st, &cs);
        uint32_t target = (uint32_t)llround(cases[i].ratio * orig->face_count);
        print_message("%s %g: %u faces (target %u), %u flips, hausdorff %.4f, repaired %u\n", cases[i].name,
                      cases[i].ratio, m->face_count, target, cs.flips, cs.hausdorff_rel, st.repaired_folds);
        assert_int_equal(cs.flips, 0);
        assert_true(cs.manifold_a && cs.manifold_b);
        assert_true(m->face_count <= target + 1 + cases[i].over_target * target);
        assert_true(cs.hausdorff_rel < cases[i].max_hausdorff);
        geo_mesh_destroy(orig);
        geo_mesh_destroy(m);
    }
}

/* Camel's hooves have a sharp rim and its ears are thin: with area-weighted
 * planes the small faces there carried little weight and halving the mesh
 * cut them by 0.00094 of the diagonal (the worst distance, at a hoof's rim
 * vertex). CGAL's edge_collapse with Garland-Heckbert planes keeps them
 * within 0.00048 under the same measure; the result must stay near that,
 * with no face against the source. */
static void test_half_camel_keeps_its_creases(void **state)
{
    (void)state;
    geo_mesh *orig = load_cgal_mesh("camel.off");
    if (!orig) {
        skip();
        return;
    }
    geo_lod_stats st;
    geo_compare_stats cs;
    geo_mesh *m = simplified_and_compared(orig, 0.5, &st, &cs);
    print_message("camel 50%%: %u faces, hausdorff %.6f, rms %.7f\n", m->face_count, cs.hausdorff_rel, cs.rms_rel);
    assert_int_equal(m->face_count, (uint32_t)llround(0.5 * orig->face_count));
    assert_true(cs.hausdorff_rel < 0.0006);
    assert_true(cs.manifold_b);
    geo_mesh_destroy(orig);
    geo_mesh_destroy(m);
}

/* Colour error in the quadric: a flat grid whose colour varies along x
 * only. Geometry alone cannot tell where to keep vertices; with a colour
 * weight, the result must follow the colour field more closely (measured
 * by sampling each output face against the analytic field). */
static float colour_field(float x)
{
    return 0.5f + 0.5f * sinf(9.0f * x);
}

static double colour_error(const geo_mesh *m)
{
    double sum = 0;
    uint32_t n = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *t = m->indices + (size_t)f * 3;
        for (int i = 0; i <= 4; i++)
            for (int j = 0; i + j <= 4; j++) {
                float u = i / 4.0f, v = j / 4.0f, w = 1 - u - v;
                float x = u * m->positions[t[0] * 3] + v * m->positions[t[1] * 3] + w * m->positions[t[2] * 3];
                float c = u * m->colors[t[0] * 4] + v * m->colors[t[1] * 4] + w * m->colors[t[2] * 4];
                double e = c - colour_field(x);
                sum += e * e;
                n++;
            }
    }
    return sqrt(sum / n);
}

static void test_colour_weight_follows_the_field(void **state)
{
    (void)state;
    double error[2];
    for (int weighted = 0; weighted < 2; weighted++) {
        geo_mesh *m = make_grid(48);
        assert_geo_ok(geo_mesh_enable_attributes(m, GEO_ATTR_COLOR));
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            float c = colour_field(m->positions[v * 3]);
            for (int k = 0; k < 3; k++)
                m->colors[v * 4 + k] = c;
            m->colors[v * 4 + 3] = 1;
        }
        geo_lod_options o = geo_lod_options_default();
        o.target_ratio = 0.1;
        o.attribute_weights[2] = weighted ? 1.0f : 0.0f;
        geo_lod_stats st;
        assert_geo_ok(geo_lod_simplify(m, &o, &st));
        geo_mesh_report r;
        assert_geo_ok(geo_mesh_validate(m, &r));
        assert_true(r.manifold);
        /* Still flat: the colour never pulls vertices off the plane. */
        for (uint32_t v = 0; v < m->vertex_count; v++)
            assert_true(fabsf(m->positions[v * 3 + 2]) < 1e-5f);
        error[weighted] = colour_error(m);
        geo_mesh_destroy(m);
    }
    print_message("grid colour RMS at 10%%: %.4f without weight, %.4f with\n", error[0], error[1]);
    assert_true(error[1] < 0.7 * error[0]);
}

static void test_bad_input(void **state)
{
    (void)state;
    geo_mesh *m = make_grid(4);
    geo_lod_options o = geo_lod_options_default();
    o.target_ratio = 1.5;
    assert_int_equal(geo_lod_simplify(m, &o, NULL), GEO_ERR_INVALID_ARGUMENT);
    o.target_ratio = 0;
    o.target_triangles = 1000; /* more than the input: nothing to do */
    uint32_t faces = m->face_count;
    assert_geo_ok(geo_lod_simplify(m, &o, NULL));
    assert_int_equal(m->face_count, faces);
    m->positions[4] = NAN;
    o.target_triangles = 4;
    assert_int_equal(geo_lod_simplify(m, &o, NULL), GEO_ERR_INVALID_DATA);
    geo_mesh_destroy(m);
}

/* The seam figures of a mesh welded by position: its boundary and
 * non-manifold edges (a seam torn open adds boundary edges, slivers on its
 * sides non-manifold ones), and its seam edges (open in index space, closed
 * after welding). */
typedef struct seam_figures {
    uint32_t boundary, nonmanifold, seam;
} seam_figures;

static int compare_u64(const void *x, const void *y)
{
    uint64_t a = *(const uint64_t *)x, b = *(const uint64_t *)y;
    return a < b ? -1 : a > b;
}

static uint64_t undirected(uint32_t a, uint32_t b)
{
    return a < b ? (uint64_t)a << 32 | b : (uint64_t)b << 32 | a;
}

/* How many times key occurs in the sorted keys. */
static uint32_t occurrences(const uint64_t *keys, size_t n, uint64_t key)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (keys[mid] < key)
            lo = mid + 1;
        else
            hi = mid;
    }
    uint32_t count = 0;
    while (lo + count < n && keys[lo + count] == key)
        count++;
    return count;
}

static seam_figures measure_seams(const geo_mesh *m)
{
    seam_figures f = {0, 0, 0};
    geo_mesh *w;
    assert_geo_ok(geo_mesh_copy(m, &w));
    uint32_t *remap = malloc(((size_t)m->vertex_count + 1) * sizeof *remap);
    assert_non_null(remap);
    geo_weld_options wo = geo_weld_options_default();
    wo.positions_only = true;
    assert_geo_ok(geo_mesh_weld(w, &wo, remap, NULL));
    geo_mesh_report r;
    assert_geo_ok(geo_mesh_validate(w, &r));
    f.boundary = (uint32_t)r.boundary_edges;
    f.nonmanifold = (uint32_t)r.nonmanifold_edges;
    geo_mesh_destroy(w);
    size_t n = (size_t)m->face_count * 3;
    uint64_t *index = malloc((n + 1) * sizeof *index), *welded = malloc((n + 1) * sizeof *welded);
    assert_true(index && welded);
    for (size_t i = 0; i < n; i++) {
        uint32_t a = m->indices[i], b = m->indices[i - i % 3 + (i % 3 + 1) % 3];
        index[i] = undirected(a, b);
        welded[i] = undirected(remap[a], remap[b]);
    }
    qsort(index, n, sizeof *index, compare_u64);
    qsort(welded, n, sizeof *welded, compare_u64);
    for (size_t i = 0; i < n; i++) {
        if (occurrences(index, n, index[i]) != 1)
            continue;
        uint32_t a = (uint32_t)(index[i] >> 32), b = (uint32_t)index[i];
        f.seam += remap[a] != remap[b] && occurrences(welded, n, undirected(remap[a], remap[b])) >= 2;
    }
    free(index);
    free(welded);
    free(remap);
    return f;
}

/* Simplifies a textured mesh to `ratio` and checks the seams: the welded
 * surface keeps its boundary and non-manifold edge counts (no crack, no
 * sliver), the seam edges shrink with the mesh (they move along the seam
 * in pairs rather than staying put), and no face flips (at 1% of Spot,
 * 58 triangles, one face still does). */
static void check_seams_simplify(geo_mesh *m, double ratio, float uv_weight, float normal_weight, uint32_t fixed,
                                 const char *name)
{
    seam_figures before = measure_seams(m);
    assert_true(before.seam > 0);
    geo_mesh *orig;
    assert_geo_ok(geo_mesh_copy(m, &orig));
    geo_lod_options o = geo_lod_options_default();
    o.target_ratio = ratio;
    o.attribute_weights[0] = uv_weight;
    o.attribute_weights[1] = normal_weight;
    geo_lod_stats st;
    assert_geo_ok(geo_lod_simplify(m, &o, &st));
    seam_figures after = measure_seams(m);
    print_message("%s at %g (uv weight %g, normal weight %g): %llu -> %llu triangles, seam edges %u -> %u, "
                  "welded boundary %u -> %u, non-manifold %u -> %u\n",
                  name, ratio, uv_weight, normal_weight, (unsigned long long)st.triangles_in,
                  (unsigned long long)st.triangles_out, before.seam, after.seam, before.boundary, after.boundary,
                  before.nonmanifold, after.nonmanifold);
    assert_true(st.triangles_out <= st.triangles_target + st.triangles_target / 10 + 8);
    assert_int_equal(after.boundary, before.boundary);
    assert_int_equal(after.nonmanifold, before.nonmanifold);
    /* Seams shrink like a curve on the surface does: with the square root of
     * the triangle count (but for `fixed` edges between locked vertices). */
    assert_true(after.seam >= fixed);
    double left = after.seam - fixed, had = before.seam - fixed;
    assert_true(left * left < 2 * ratio * had * had + 64);
    geo_compare_options co = geo_compare_options_default();
    co.samples = 20000;
    geo_compare_stats cs;
    assert_geo_ok(geo_mesh_compare(orig, m, &co, &cs));
    assert_true(cs.flips <= (ratio < 0.05 ? 1u : 0u));
    geo_mesh_destroy(orig);
}

/* A sphere with a cylindrical map: one seam along a meridian, made here so
 * the test needs no data. Each pole is split per face (a vertex with many
 * wedges, which stays), so its fan's 2 x slices seam edges stay too. */
static void test_uv_sphere_seam_simplifies(void **state)
{
    (void)state;
    const float weights[2][2] = {{0, 0}, {1, 0.1f}};
    for (int i = 0; i < 2; i++) {
        geo_mesh *m = test_make_sphere(32, 64);
        geo_uv_options uo = geo_uv_options_default();
        uo.map = GEO_UV_CYLINDRICAL;
        assert_geo_ok(geo_mesh_generate_uvs(m, &uo, NULL));
        check_seams_simplify(m, 0.1, weights[i][0], weights[i][1], 2 * 2 * 64, "uv sphere");
        geo_mesh_destroy(m);
    }
}

/* The material boundary of m: vertices used by faces of two materials,
 * counted, with their largest |z| and the number of boundary edges. */
static void material_boundary(const geo_mesh *m, uint32_t *vertices, uint32_t *edges, double *max_z)
{
    uint32_t *seen = calloc(m->vertex_count, sizeof *seen);
    assert_non_null(seen);
    for (uint32_t f = 0; f < m->face_count; f++)
        for (uint32_t i = m->face_offsets[f]; i < m->face_offsets[f + 1]; i++)
            seen[m->indices[i]] |= 1u << m->face_materials[f];
    *vertices = 0, *max_z = 0;
    for (uint32_t v = 0; v < m->vertex_count; v++)
        if (seen[v] == 3) {
            ++*vertices;
            *max_z = fmax(*max_z, fabs(m->positions[(size_t)v * 3 + 2]));
        }
    /* Edges from a material-0 face whose two ends are both on the boundary
     * and whose face across is of material 1: each boundary edge once. */
    *edges = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        if (m->face_materials[f] != 0)
            continue;
        for (uint32_t k = 0; k < 3; k++) {
            uint32_t a = m->indices[f * 3 + k], b = m->indices[f * 3 + (k + 1) % 3];
            for (uint32_t g = 0; g < m->face_count; g++) {
                if (m->face_materials[g] != 1)
                    continue;
                const uint32_t *y = m->indices + g * 3;
                for (uint32_t j = 0; j < 3; j++)
                    *edges += y[j] == b && y[(j + 1) % 3] == a;
            }
        }
    }
    free(seen);
}

/* A sphere whose two hemispheres have different materials over shared
 * vertices (no seam: the boundary is the equator's ring of vertices). The
 * boundary vertices move only along it, so every one stays on the equator,
 * the boundary stays one closed line (as many edges as vertices), and it
 * shrinks with the surface. */
static void test_material_boundary_simplifies(void **state)
{
    (void)state;
    geo_mesh *m = test_make_sphere(32, 64);
    assert_true(geo_mesh_is_triangles(m));
    assert_geo_ok(geo_mesh_enable_face_materials(m));
    geo_material mat;
    geo_material_init(&mat);
    uint32_t id;
    for (int i = 0; i < 2; i++) {
        mat.name = i ? "north" : "south";
        assert_geo_ok(geo_mesh_add_material(m, &mat, &id));
    }
    for (uint32_t f = 0; f < m->face_count; f++) {
        double z = 0;
        for (uint32_t k = 0; k < 3; k++)
            z += m->positions[(size_t)m->indices[f * 3 + k] * 3 + 2];
        m->face_materials[f] = z > 0;
    }
    uint32_t vertices, edges;
    double max_z;
    material_boundary(m, &vertices, &edges, &max_z);
    assert_int_equal(vertices, 64);
    assert_int_equal(edges, 64);
    assert_true(max_z < 1e-6);
    geo_mesh *orig;
    assert_geo_ok(geo_mesh_copy(m, &orig));
    geo_lod_options o = geo_lod_options_default();
    o.target_ratio = 0.1;
    geo_lod_stats st;
    assert_geo_ok(geo_lod_simplify(m, &o, &st));
    material_boundary(m, &vertices, &edges, &max_z);
    print_message("two-material sphere at 0.1: %llu -> %llu triangles, boundary 64 -> %u vertices, %u edges, "
                  "max |z| %g\n",
                  (unsigned long long)st.triangles_in, (unsigned long long)st.triangles_out, vertices, edges, max_z);
    assert_true(st.triangles_out <= st.triangles_target + st.triangles_target / 10 + 8);
    assert_true(max_z < 1e-5);
    assert_int_equal(edges, vertices);
    assert_true(vertices >= 3 && vertices < 40);
    geo_compare_options co = geo_compare_options_default();
    co.samples = 20000;
    geo_compare_stats cs;
    assert_geo_ok(geo_mesh_compare(orig, m, &co, &cs));
    assert_int_equal(cs.flips, 0);
    assert_true(cs.manifold_b);
    geo_mesh_destroy(orig);
    geo_mesh_destroy(m);
}

/* A progressive mesh of the uv sphere: seam collapses come in pairs, and no
 * level splits one (every level's welded surface stays closed). */
static void test_progressive_keeps_seams_closed(void **state)
{
    (void)state;
    geo_mesh *m = test_make_sphere(16, 32);
    geo_uv_options uo = geo_uv_options_default();
    uo.map = GEO_UV_CYLINDRICAL;
    assert_geo_ok(geo_mesh_generate_uvs(m, &uo, NULL));
    seam_figures before = measure_seams(m);
    geo_progressive_mesh *pm;
    geo_lod_options o = geo_lod_options_default();
    o.target_ratio = 0.05;
    assert_geo_ok(geo_lod_progressive(m, &o, &pm, NULL));
    uint32_t below = UINT32_MAX;
    for (uint32_t n = pm->base_vertices; n <= pm->mesh->vertex_count; n++) {
        geo_mesh *lv;
        assert_geo_ok(geo_progressive_extract(pm, n, &lv));
        seam_figures f = measure_seams(lv);
        assert_int_equal(f.boundary, before.boundary);
        assert_int_equal(f.nonmanifold, before.nonmanifold);
        below = f.seam < below ? f.seam : below;
        geo_mesh_destroy(lv);
    }
    assert_true(below < before.seam); /* the seam did collapse */
    geo_progressive_destroy(pm);
    geo_mesh_destroy(m);
}

/* Spot with its own atlas (576 seam edges), which stalled at its seams. */
static void check_spot(double ratio, float uv_weight, float normal_weight)
{
    char path[1024];
    if (!test_shared_data("models/spot/spot_triangulated.obj", path, sizeof path))
        skip();
    geo_mesh *m;
    assert_geo_ok(geo_mesh_read(path, NULL, &m, NULL));
    check_seams_simplify(m, ratio, uv_weight, normal_weight, 0, "spot");
    geo_mesh_destroy(m);
}

static void test_textured_seams(void **state)
{
    (void)state;
    check_spot(0.1, 0, 0);
    check_spot(0.01, 0, 0);
}

/* The attribute quadrics must not tear seams either. */
static void test_textured_seams_with_attribute_weights(void **state)
{
    (void)state;
    check_spot(0.1, 1, 0.1f);
}

/* ---- the mesh's allocator ---------------------------------------------- */

/* lod's working state, its results and the .pm reader allocate and free
 * through the mesh's allocator, each block with the size it was given. */
static void test_allocator_throughout(void **state)
{
    (void)state;
    test_tracking t;
    geo_allocator a = test_tracking_allocator(&t);
    geo_mesh *sphere = test_make_sphere(16, 32), *m;
    assert_geo_ok(geo_mesh_create(&a, &m));
    assert_geo_ok(geo_mesh_append(m, sphere));
    geo_mesh_destroy(sphere);
    /* Coarse enough for the fold repair to build the source grid. */
    geo_lod_options o = geo_lod_options_default();
    o.target_ratio = 0.02;
    geo_mesh *copy;
    assert_geo_ok(geo_mesh_copy(m, &copy));
    assert_geo_ok(geo_lod_simplify(copy, &o, NULL));
    assert_ptr_equal(copy->allocator, &a);
    geo_mesh_destroy(copy);
    const double ratios[2] = {0.5, 0.1};
    geo_mesh *out[2];
    assert_geo_ok(geo_lod_simplify_levels(m, NULL, ratios, 2, out, NULL));
    geo_mesh_destroy(out[0]);
    geo_mesh_destroy(out[1]);
    geo_progressive_mesh *pm, *back;
    assert_geo_ok(geo_lod_progressive(m, &o, &pm, NULL));
    char path[4096];
    test_tmp_path("allocator.pm", path, sizeof path);
    assert_geo_ok(geo_pm_write(pm, path));
    assert_geo_ok(geo_pm_read(path, &a, &back));
    assert_int_equal(back->mesh->vertex_count, pm->mesh->vertex_count);
    assert_int_equal(back->base_vertices, pm->base_vertices);
    assert_memory_equal(back->collapse_to, pm->collapse_to, pm->mesh->vertex_count * sizeof *pm->collapse_to);
    geo_progressive_destroy(back);
    geo_progressive_destroy(pm);
    remove(path);
    geo_mesh_destroy(m);
    assert_int_equal(t.mismatches, 0);
    assert_int_equal(t.live_bytes, 0);
}

/* Every mode and backend name maps back to its value; an unknown one is
 * refused, *out left alone, and the message lists the valid names. */
static void test_names(void **state)
{
    (void)state;
    for (int v = GEO_LOD_COLLAPSE; v <= GEO_LOD_HALFEDGE; v++) {
        geo_lod_mode back = GEO_LOD_COLLAPSE;
        assert_int_equal(geo_lod_mode_from_name(geo_lod_mode_name((geo_lod_mode)v), &back), GEO_OK);
        assert_int_equal(back, v);
    }
    geo_lod_mode mode = GEO_LOD_HALFEDGE;
    assert_int_equal(geo_lod_mode_from_name("vertex", &mode), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(mode, GEO_LOD_HALFEDGE);
    assert_string_equal(geo_last_error(), "unknown mode 'vertex' (expected collapse or halfedge)");
    geo_lod_backend backend = GEO_LOD_BACKEND_CGAL;
    assert_int_equal(geo_lod_backend_from_name("meshopt", &backend), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(backend, GEO_LOD_BACKEND_CGAL);
    assert_string_equal(geo_last_error(), "unknown backend 'meshopt' (expected geo, openmesh or cgal)");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere_keeps_shape_and_topology),
        cmocka_unit_test(test_collapse_keeps_volume_better_than_vertex_removal),
        cmocka_unit_test(test_flat_grid_border),
        cmocka_unit_test(test_levels_and_progressive),
        cmocka_unit_test(test_compare_measures_known_distances),
        cmocka_unit_test(test_bvh_nearest_matches_brute_force),
        cmocka_unit_test(test_coarse_torus_has_no_folds),
        cmocka_unit_test(test_real_meshes_have_no_flips),
        cmocka_unit_test(test_half_camel_keeps_its_creases),
        cmocka_unit_test(test_colour_weight_follows_the_field),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_uv_sphere_seam_simplifies),
        cmocka_unit_test(test_material_boundary_simplifies),
        cmocka_unit_test(test_progressive_keeps_seams_closed),
        cmocka_unit_test(test_textured_seams),
        cmocka_unit_test(test_textured_seams_with_attribute_weights),
        cmocka_unit_test(test_allocator_throughout),
        cmocka_unit_test(test_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
