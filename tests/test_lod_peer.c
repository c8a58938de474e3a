/* The peer simplifiers (OpenMesh Decimater, CGAL GH edge collapse) against
 * libgeo's: counts reached, topology kept, distances to the input measured
 * independently with geo_mesh_compare, and libgeo's Hausdorff distance next
 * to the best peer's on CGAL's real meshes. Peers that are not built in are
 * checked for GEO_ERR_UNSUPPORTED instead. */
#define _POSIX_C_SOURCE 200809L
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

static const geo_lod_backend peers[] = {GEO_LOD_BACKEND_OPENMESH, GEO_LOD_BACKEND_CGAL};
#define PEER_COUNT 2

/* A flat square grid (open), z = 0, with a slight bump so that interior
 * collapses have a cost. */
static geo_mesh *make_grid(int n)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    for (int y = 0; y <= n; y++)
        for (int x = 0; x <= n; x++) {
            float u = (float)x / n, v = (float)y / n;
            assert_geo_ok(geo_mesh_add_vertex(m, u, v, 0.05f * sinf(3 * u) * sinf(3 * v), NULL));
        }
    for (int y = 0; y < n; y++)
        for (int x = 0; x < n; x++) {
            uint32_t a = y * (n + 1) + x;
            uint32_t t[6] = {a, a + 1, a + n + 2, a, a + n + 2, a + n + 1};
            assert_geo_ok(geo_mesh_add_faces(m, t, 2, 3));
        }
    return m;
}

/* Extracts one mesh of CGAL's data archive into this test's own temp dir
 * (not shared with other tests running in parallel). */
static geo_mesh *load_cgal(const char *name)
{
    const char *tar = getenv("CGAL_DATA_TAR");
    if (!tar || access(tar, R_OK) != 0) {
        print_message("skip: CGAL data archive not found (libcgal-dev)\n");
        return NULL;
    }
    char dir[4096], path[8192], cmd[16384];
    test_tmp_path("cgal_lod_peer", dir, sizeof dir);
    snprintf(path, sizeof path, "%s/data/meshes/%s", dir, name);
    if (access(path, R_OK) != 0) {
        snprintf(cmd, sizeof cmd, "mkdir -p '%s' && tar xzf '%s' -C '%s' 'data/meshes/%s' 2>/dev/null", dir, tar, dir,
                 name);
        if (system(cmd) != 0 || access(path, R_OK) != 0) {
            print_message("skip: %s not in the CGAL data archive\n", name);
            return NULL;
        }
    }
    geo_mesh *m;
    assert_geo_ok(geo_mesh_read(path, NULL, &m, NULL));
    return m;
}

static geo_compare_stats compare(const geo_mesh *a, const geo_mesh *b)
{
    geo_compare_options co = geo_compare_options_default();
    co.samples = 100000;
    co.seed = 5;
    geo_compare_stats cs;
    assert_geo_ok(geo_mesh_compare(a, b, &co, &cs));
    return cs;
}

static void test_backend_names(void **state)
{
    (void)state;
    for (int b = 0; b < 3; b++) {
        geo_lod_backend parsed;
        assert_geo_ok(geo_lod_backend_from_name(geo_lod_backend_name((geo_lod_backend)b), &parsed));
        assert_int_equal(parsed, b);
    }
    geo_lod_backend parsed;
    assert_int_equal(geo_lod_backend_from_name("meshlab", &parsed), GEO_ERR_INVALID_ARGUMENT);
    assert_true(geo_lod_backend_available(GEO_LOD_BACKEND_GEO));
#ifdef GEO_HAVE_OPENMESH
    assert_true(geo_lod_backend_available(GEO_LOD_BACKEND_OPENMESH));
#endif
#ifdef GEO_HAVE_CGAL_LOD
    assert_true(geo_lod_backend_available(GEO_LOD_BACKEND_CGAL));
#endif
    /* Without the library the call fails cleanly and leaves the mesh alone. */
    for (int p = 0; p < PEER_COUNT; p++) {
        if (geo_lod_backend_available(peers[p]))
            continue;
        geo_mesh *m = test_make_sphere(8, 16);
        uint32_t faces = m->face_count;
        assert_int_equal(geo_lod_peer_simplify(m, peers[p], NULL, NULL), GEO_ERR_UNSUPPORTED);
        assert_non_null(strstr(geo_last_error(), "needs a build with GEO_WITH_"));
        assert_int_equal(m->face_count, faces);
        geo_mesh_destroy(m);
    }
}

/* A closed sphere: every peer reaches the count, keeps the surface closed,
 * oriented and of genus 0, and stays close to the unit sphere. */
static void test_sphere(void **state)
{
    (void)state;
    int ran = 0;
    for (int p = 0; p < PEER_COUNT; p++) {
        if (!geo_lod_backend_available(peers[p]))
            continue;
        ran++;
        geo_mesh *m = test_make_sphere(32, 64), *orig;
        assert_geo_ok(geo_mesh_copy(m, &orig));
        geo_lod_options o = geo_lod_options_default();
        o.target_triangles = m->face_count / 10;
        geo_lod_stats st;
        assert_geo_ok(geo_lod_peer_simplify(m, peers[p], &o, &st));
        assert_int_equal(st.triangles_out, m->face_count);
        assert_int_equal(st.triangles_in, orig->face_count);
        assert_int_equal(st.triangles_target, o.target_triangles);
        assert_true(m->face_count <= o.target_triangles && m->face_count + 2 >= o.target_triangles);
        assert_true(st.collapses > 0 && st.error > 0 && st.error < 0.05);
        geo_mesh_report r;
        assert_geo_ok(geo_mesh_validate(m, &r));
        assert_true(r.closed && r.manifold && r.oriented);
        assert_int_equal(r.euler, 2);
        geo_compare_stats cs = compare(orig, m);
        print_message("sphere 10%% %-8s: %u triangles, hausdorff/diag %.5f, error %.3g, %u flips\n",
                      geo_lod_backend_name(peers[p]), m->face_count, cs.hausdorff_rel, st.error, cs.flips);
        assert_true(cs.hausdorff_rel < 0.02);
        geo_mesh_destroy(orig);
        geo_mesh_destroy(m);
    }
    if (!ran)
        skip();
}

/* CGAL's bunny00 (closed) and elephant at 10%: counts, manifold output, the
 * distance to the input, and libgeo within 2x of the best peer. */
static void test_cross_check_real_meshes(void **state)
{
    (void)state;
    if (!geo_lod_backend_available(GEO_LOD_BACKEND_OPENMESH) && !geo_lod_backend_available(GEO_LOD_BACKEND_CGAL)) {
        print_message("skip: no peer simplifier built in\n");
        skip();
    }
    static const char *names[] = {"bunny00.off", "elephant.off"};
    /* The peers' templates under ASan take minutes on bunny00's 75k
     * triangles; the sanitizer run checks memory, elephant covers that. */
    const char *sanitize = getenv("GEO_TEST_SANITIZE");
    int first = sanitize && strcmp(sanitize, "1") == 0 ? 1 : 0;
    if (first)
        print_message("bunny00 left out under the sanitizers\n");
    for (int i = first; i < 2; i++) {
        geo_mesh *in = load_cgal(names[i]);
        if (!in)
            skip();
        geo_mesh_report rin;
        assert_geo_ok(geo_mesh_validate(in, &rin));
        double best_peer = INFINITY, geo_hausdorff = NAN;
        for (int b = 0; b < 3; b++) {
            geo_lod_backend backend = (geo_lod_backend)b;
            if (!geo_lod_backend_available(backend))
                continue;
            geo_mesh *m;
            assert_geo_ok(geo_mesh_copy(in, &m));
            geo_lod_options o = geo_lod_options_default();
            o.target_ratio = 0.1;
            geo_lod_stats st;
            assert_geo_ok(geo_lod_peer_simplify(m, backend, &o, &st));
            uint64_t target = (uint64_t)llround(0.1 * (double)in->face_count);
            assert_true(m->face_count <= target + 2 && m->face_count + 2 >= target);
            geo_compare_stats cs = compare(in, m);
            print_message("%-12s 10%% %-8s: %6u triangles, hausdorff/diag %.5f, rms/diag %.6f, %3u flips, "
                          "manifold %s, %.3f s\n",
                          names[i], geo_lod_backend_name(backend), m->face_count, cs.hausdorff_rel, cs.rms_rel,
                          cs.flips, cs.manifold_b ? "yes" : "no", st.seconds);
            if (rin.manifold)
                assert_true(cs.manifold_b);
            assert_true(cs.hausdorff_rel < 0.03);
            if (backend == GEO_LOD_BACKEND_GEO)
                geo_hausdorff = cs.hausdorff_rel;
            else
                best_peer = fmin(best_peer, cs.hausdorff_rel);
            geo_mesh_destroy(m);
        }
        assert_true(geo_hausdorff <= 2 * best_peer);
        geo_mesh_destroy(in);
    }
}

/* A limit on the error alone: collapses stop within it, and a tighter
 * limit keeps more triangles. */
static void test_max_error(void **state)
{
    (void)state;
    int ran = 0;
    for (int p = 0; p < PEER_COUNT; p++) {
        if (!geo_lod_backend_available(peers[p]))
            continue;
        ran++;
        uint32_t kept[2];
        const double limits[2] = {0.002, 0.0005};
        for (int k = 0; k < 2; k++) {
            geo_mesh *m = test_make_sphere(32, 64);
            double diag = geo_mesh_diagonal(m);
            uint32_t faces = m->face_count;
            geo_lod_options o = geo_lod_options_default();
            o.max_error = limits[k];
            geo_lod_stats st;
            assert_geo_ok(geo_lod_peer_simplify(m, peers[p], &o, &st));
            /* CGAL re-costs every edge at a changed vertex, so its bound is
             * exact; OpenMesh checks a collapse's cost when queueing it and
             * does not re-queue all vertices next to a changed quadric, so
             * it may overshoot a little (see geo/lod_peer.h). */
            double slack = peers[p] == GEO_LOD_BACKEND_OPENMESH ? 1.1 : 1.0;
            assert_true(st.error <= slack * limits[k] * diag);
            assert_true(m->face_count < faces);
            kept[k] = m->face_count;
            geo_mesh_destroy(m);
        }
        print_message("sphere --error %-8s: %u triangles at 0.002, %u at 0.0005\n", geo_lod_backend_name(peers[p]),
                      kept[0], kept[1]);
        assert_true(kept[1] > kept[0]);
    }
    if (!ran)
        skip();
}

/* lock_border: every boundary vertex of the input survives in place. */
static void test_lock_border(void **state)
{
    (void)state;
    int ran = 0;
    for (int p = 0; p < PEER_COUNT; p++) {
        if (!geo_lod_backend_available(peers[p]))
            continue;
        ran++;
        const int n = 16;
        geo_mesh *m = make_grid(n);
        geo_lod_options o = geo_lod_options_default();
        o.target_ratio = 0.2;
        o.lock_border = true;
        geo_lod_stats st;
        assert_geo_ok(geo_lod_peer_simplify(m, peers[p], &o, &st));
        assert_int_equal(st.locked_vertices, 4 * n);
        for (int i = 0; i <= n; i++) {
            float border[4][2] = {{(float)i / n, 0}, {(float)i / n, 1}, {0, (float)i / n}, {1, (float)i / n}};
            for (int s = 0; s < 4; s++) {
                bool found = false;
                for (uint32_t v = 0; v < m->vertex_count && !found; v++)
                    found = m->positions[v * 3] == border[s][0] && m->positions[v * 3 + 1] == border[s][1];
                assert_true(found);
            }
        }
        geo_mesh_report r;
        assert_geo_ok(geo_mesh_validate(m, &r));
        assert_int_equal(r.boundary_edges, 4 * n);
        geo_mesh_destroy(m);
    }
    if (!ran)
        skip();
}

static void test_bad_input(void **state)
{
    (void)state;
    int ran = 0;
    for (int p = 0; p < PEER_COUNT; p++) {
        geo_lod_backend b = peers[p];
        if (!geo_lod_backend_available(b))
            continue;
        ran++;
        geo_lod_options o = geo_lod_options_default();
        o.target_triangles = 1;

        /* Three triangles on one edge. */
        geo_mesh *m;
        assert_geo_ok(geo_mesh_create(NULL, &m));
        const float v[5][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
        for (int i = 0; i < 5; i++)
            assert_geo_ok(geo_mesh_add_vertex(m, v[i][0], v[i][1], v[i][2], NULL));
        const uint32_t fin[9] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
        assert_geo_ok(geo_mesh_add_faces(m, fin, 3, 3));
        assert_int_equal(geo_lod_peer_simplify(m, b, &o, NULL), GEO_ERR_INVALID_DATA);
        assert_non_null(strstr(geo_last_error(), "manifold"));
        assert_int_equal(m->face_count, 3);
        geo_mesh_destroy(m);

        /* Two fans meeting at one vertex (a bowtie). */
        assert_geo_ok(geo_mesh_create(NULL, &m));
        const float w[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
        for (int i = 0; i < 5; i++)
            assert_geo_ok(geo_mesh_add_vertex(m, w[i][0], w[i][1], w[i][2], NULL));
        const uint32_t bow[6] = {0, 1, 2, 0, 3, 4};
        assert_geo_ok(geo_mesh_add_faces(m, bow, 2, 3));
        assert_int_equal(geo_lod_peer_simplify(m, b, &o, NULL), GEO_ERR_INVALID_DATA);
        geo_mesh_destroy(m);

        /* Inconsistent orientation: one sphere face reversed. */
        m = test_make_sphere(8, 16);
        uint32_t *c = m->indices + m->face_offsets[5];
        uint32_t t = c[1];
        c[1] = c[2], c[2] = t;
        assert_int_equal(geo_lod_peer_simplify(m, b, &o, NULL), GEO_ERR_INVALID_DATA);
        assert_non_null(strstr(geo_last_error(), "oriented"));
        geo_mesh_destroy(m);

        /* NaN, bad ratio, a target above the input, an empty mesh. */
        m = test_make_sphere(8, 16);
        uint32_t faces = m->face_count;
        o.target_triangles = 0;
        o.target_ratio = 1.5;
        assert_int_equal(geo_lod_peer_simplify(m, b, &o, NULL), GEO_ERR_INVALID_ARGUMENT);
        o.target_ratio = 0;
        o.target_triangles = 10 * faces;
        geo_lod_stats st;
        assert_geo_ok(geo_lod_peer_simplify(m, b, &o, &st));
        assert_int_equal(m->face_count, faces);
        assert_int_equal(st.triangles_out, faces);
        o.target_triangles = 4;
        m->positions[7] = NAN;
        assert_int_equal(geo_lod_peer_simplify(m, b, &o, NULL), GEO_ERR_INVALID_DATA);
        geo_mesh_destroy(m);

        assert_geo_ok(geo_mesh_create(NULL, &m));
        assert_geo_ok(geo_lod_peer_simplify(m, b, NULL, &st));
        assert_int_equal(st.triangles_out, 0);
        assert_int_equal(m->face_count, 0);
        geo_mesh_destroy(m);
    }
    if (!ran)
        skip();
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_backend_names),
        cmocka_unit_test(test_sphere),
        cmocka_unit_test(test_cross_check_real_meshes),
        cmocka_unit_test(test_max_error),
        cmocka_unit_test(test_lock_border),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
