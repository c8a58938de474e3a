/* BSP trees: build statistics and invariants (area kept, fragments on their
 * faces' planes), limits, the painter's order checked against a z-buffer
 * render by a small software rasteriser, frustum culling, point
 * classification against ray-parity, and CSG volumes. */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "geo/bsp.h"
#include "geo/io.h"
#include "geo/shapes.h"

/* Extracts one mesh of CGAL's data archive into the test temp dir. */
static const char *cgal_mesh(const char *name, char *buf, size_t size)
{
    const char *tar = getenv("CGAL_DATA_TAR");
    if (!tar || access(tar, R_OK) != 0) {
        print_message("skip: CGAL data archive not found\n");
        return NULL;
    }
    char dir[4096];
    test_tmp_path("cgal", dir, sizeof dir);
    snprintf(buf, size, "%s/data/meshes/%s", dir, name);
    if (access(buf, R_OK) == 0)
        return buf;
    char cmd[16384];
    snprintf(cmd, sizeof cmd, "mkdir -p '%s' && tar xzf '%s' -C '%s' 'data/meshes/%s' 2>/dev/null", dir, tar, dir,
             name);
    if (system(cmd) != 0 || access(buf, R_OK) != 0) {
        print_message("skip: %s not in the CGAL data archive\n", name);
        return NULL;
    }
    return buf;
}

static geo_mesh *load_cgal(const char *name)
{
    char path[8192];
    if (!cgal_mesh(name, path, sizeof path))
        return NULL;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_read(path, NULL, &m, NULL));
    return m;
}

static double poly_area(const geo_poly_vertex *v, uint32_t n)
{
    double s[3] = {0, 0, 0};
    for (uint32_t i = 1; i + 1 < n; i++) {
        double e1[3], e2[3];
        for (int k = 0; k < 3; k++) {
            e1[k] = v[i].position[k] - v[0].position[k];
            e2[k] = v[i + 1].position[k] - v[0].position[k];
        }
        s[0] += e1[1] * e2[2] - e1[2] * e2[1];
        s[1] += e1[2] * e2[0] - e1[0] * e2[2];
        s[2] += e1[0] * e2[1] - e1[1] * e2[0];
    }
    return 0.5 * sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
}

static void test_build_strategies(void **state)
{
    (void)state;
    geo_mesh *m = load_cgal("elephant.off");
    if (!m) {
        skip();
        return;
    }
    assert_int_equal(m->face_count, 5558);
    double area = geo_mesh_area(m), eps = geo_plane_tolerance(geo_mesh_diagonal(m));
    const geo_bsp_strategy strategies[] = {GEO_BSP_FIRST, GEO_BSP_RANDOM, GEO_BSP_BALANCED};
    double growth[3];
    for (int s = 0; s < 3; s++) {
        geo_bsp_options o = geo_bsp_options_default();
        o.strategy = strategies[s];
        o.seed = 7;
        geo_bsp *b;
        geo_bsp_stats st;
        assert_geo_ok(geo_bsp_build(m, &o, &b, &st));
        print_message("%s: growth %.3f, %u nodes, %u splits, depth %u, mean leaf %.1f, %.1f ms, %.1f MB\n",
                      geo_bsp_strategy_name(strategies[s]), st.growth, st.nodes, st.splits, st.max_depth,
                      st.mean_leaf_depth, st.seconds * 1e3, st.memory_bytes / 1048576.0);
        assert_int_equal(st.input_polygons, 5558);
        assert_int_equal(st.fragments, geo_bsp_fragment_count(b));
        assert_true(st.fragments >= st.input_polygons);
        assert_true(st.nodes <= st.fragments);
        assert_float_equal(st.growth, (double)st.fragments / st.input_polygons, 1e-12);
        /* fragments tile the faces: total area kept, each on its face's plane */
        double sum = 0;
        uint32_t *per_face = calloc(m->face_count, sizeof *per_face);
        for (uint32_t f = 0; f < st.fragments; f++) {
            uint32_t n, src;
            const geo_poly_vertex *v = geo_bsp_fragment(b, f, &n, &src);
            assert_true(n >= 3);
            assert_true(src < m->face_count);
            per_face[src]++;
            sum += poly_area(v, n);
            geo_plane pl;
            assert_geo_ok(geo_plane_from_polygon(m->positions, geo_mesh_face(m, src), 3, &pl));
            for (uint32_t i = 0; i < n; i++)
                assert_true(fabs(geo_plane_distance(&pl, v[i].position)) <= 2 * eps);
        }
        for (uint32_t f = 0; f < m->face_count; f++)
            assert_true(per_face[f] >= 1);
        free(per_face);
        assert_float_equal(sum, area, 1e-6 * area);
        growth[s] = st.growth;
        if (strategies[s] == GEO_BSP_BALANCED) {
            assert_true(st.growth <= 1.8);
#if !defined(__SANITIZE_ADDRESS__)
            /* the goal is 0.25 s; the bound leaves room for a loaded machine */
            assert_true(st.seconds <= 2.0);
#endif
        }
        geo_bsp_destroy(b);
    }
    assert_true(growth[2] < growth[0]);
    geo_mesh_destroy(m);
}

/* A synthetic scene: n x n grid of small quads tilted at random, in a
 * column of layers, plus two interpenetrating boxes made of quads. */
static geo_mesh *scene(void)
{
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    uint64_t seed = 12345;
    for (int i = 0; i < 300; i++) {
        double c[3], u[3], v[3];
        for (int k = 0; k < 3; k++) {
            seed = seed * 6364136223846793005ull + 1442695040888963407ull;
            c[k] = ((seed >> 11) * (1.0 / 9007199254740992.0)) * 4 - 2;
        }
        for (int k = 0; k < 3; k++) {
            seed = seed * 6364136223846793005ull + 1442695040888963407ull;
            u[k] = ((seed >> 11) * (1.0 / 9007199254740992.0)) - 0.5;
            seed = seed * 6364136223846793005ull + 1442695040888963407ull;
            v[k] = ((seed >> 11) * (1.0 / 9007199254740992.0)) - 0.5;
        }
        uint32_t first;
        assert_geo_ok(geo_mesh_add_vertices(m, 4, &first));
        double corner[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
        for (int q = 0; q < 4; q++)
            for (int k = 0; k < 3; k++)
                m->positions[3 * (first + q) + k] = (float)(c[k] + corner[q][0] * u[k] + corner[q][1] * v[k]);
        uint32_t face[4] = {first, first + 1, first + 2, first + 3};
        assert_geo_ok(geo_mesh_add_face(m, face, 4));
    }
    return m;
}

/* ---- a small software rasteriser ------------------------------------------ */

#define W 256
#define H 256

typedef struct camera {
    double eye[3], fwd[3], right[3], up[3];
    double focal;
} camera;

static void look_at(camera *c, const double eye[3], const double target[3])
{
    double f[3], len = 0;
    for (int k = 0; k < 3; k++) {
        c->eye[k] = eye[k];
        f[k] = target[k] - eye[k];
        len += f[k] * f[k];
    }
    len = sqrt(len);
    for (int k = 0; k < 3; k++)
        c->fwd[k] = f[k] / len;
    double upw[3] = {0, 1, 0};
    c->right[0] = c->fwd[1] * upw[2] - c->fwd[2] * upw[1];
    c->right[1] = c->fwd[2] * upw[0] - c->fwd[0] * upw[2];
    c->right[2] = c->fwd[0] * upw[1] - c->fwd[1] * upw[0];
    len = sqrt(c->right[0] * c->right[0] + c->right[1] * c->right[1] + c->right[2] * c->right[2]);
    for (int k = 0; k < 3; k++)
        c->right[k] /= len;
    c->up[0] = c->right[1] * c->fwd[2] - c->right[2] * c->fwd[1];
    c->up[1] = c->right[2] * c->fwd[0] - c->right[0] * c->fwd[2];
    c->up[2] = c->right[0] * c->fwd[1] - c->right[1] * c->fwd[0];
    c->focal = 1.2;
}

/* Screen position and view depth; false when behind the near plane. */
static bool project(const camera *c, const double p[3], double out[3])
{
    double d[3] = {p[0] - c->eye[0], p[1] - c->eye[1], p[2] - c->eye[2]};
    double z = d[0] * c->fwd[0] + d[1] * c->fwd[1] + d[2] * c->fwd[2];
    if (z < 1e-3)
        return false;
    double x = d[0] * c->right[0] + d[1] * c->right[1] + d[2] * c->right[2];
    double y = d[0] * c->up[0] + d[1] * c->up[1] + d[2] * c->up[2];
    out[0] = (x / z * c->focal * 0.5 + 0.5) * W;
    out[1] = (0.5 - y / z * c->focal * 0.5) * H;
    out[2] = 1.0 / z; /* affine in screen space */
    return true;
}

/* Fills a triangle at pixel centres; with a depth buffer, nearer wins. */
static void raster_triangle(const double a[3], const double b[3], const double c[3], int id, int *ids, double *depth)
{
    double area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    if (area == 0)
        return;
    int x0 = (int)floor(fmin(a[0], fmin(b[0], c[0]))), x1 = (int)ceil(fmax(a[0], fmax(b[0], c[0])));
    int y0 = (int)floor(fmin(a[1], fmin(b[1], c[1]))), y1 = (int)ceil(fmax(a[1], fmax(b[1], c[1])));
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 > W - 1) x1 = W - 1;
    if (y1 > H - 1) y1 = H - 1;
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++) {
            double px = x + 0.5, py = y + 0.5;
            double w0 = ((b[0] - px) * (c[1] - py) - (b[1] - py) * (c[0] - px)) / area;
            double w1 = ((c[0] - px) * (a[1] - py) - (c[1] - py) * (a[0] - px)) / area;
            double w2 = 1 - w0 - w1;
            if (w0 < 0 || w1 < 0 || w2 < 0)
                continue;
            double z = w0 * a[2] + w1 * b[2] + w2 * c[2];
            if (depth) {
                if (z <= depth[y * W + x])
                    continue;
                depth[y * W + x] = z;
            }
            ids[y * W + x] = id;
        }
}

static void raster_polygon(const camera *cam, const double (*p)[3], uint32_t n, int id, int *ids, double *depth)
{
    double s[64][3];
    if (n > 64)
        return;
    for (uint32_t i = 0; i < n; i++)
        if (!project(cam, p[i], s[i]))
            return; /* the scenes are in front of the camera */
    for (uint32_t i = 1; i + 1 < n; i++)
        raster_triangle(s[0], s[i], s[i + 1], id, ids, depth);
}

static double painter_vs_zbuffer(const geo_mesh *m, const double eye[3], const double target[3])
{
    geo_bsp *b;
    geo_bsp_stats st;
    assert_geo_ok(geo_bsp_build(m, NULL, &b, &st));
    camera cam;
    look_at(&cam, eye, target);
    int *zb_ids = malloc(W * H * sizeof(int)), *bsp_ids = malloc(W * H * sizeof(int));
    double *depth = malloc(W * H * sizeof(double));
    for (int i = 0; i < W * H; i++) {
        zb_ids[i] = bsp_ids[i] = -1;
        depth[i] = 0;
    }
    double pts[64][3];
    for (uint32_t f = 0; f < m->face_count; f++) {
        uint32_t n = geo_mesh_face_size(m, f);
        const uint32_t *c = geo_mesh_face(m, f);
        for (uint32_t i = 0; i < n && i < 64; i++)
            for (int k = 0; k < 3; k++)
                pts[i][k] = m->positions[3 * c[i] + k];
        raster_polygon(&cam, (const double(*)[3])pts, n, (int)f, zb_ids, depth);
    }
    uint32_t count, *order = malloc(geo_bsp_fragment_count(b) * sizeof *order);
    assert_geo_ok(geo_bsp_order(b, eye, false, NULL, order, &count));
    assert_int_equal(count, geo_bsp_fragment_count(b));
    for (uint32_t i = 0; i < count; i++) {
        uint32_t n, src;
        const geo_poly_vertex *v = geo_bsp_fragment(b, order[i], &n, &src);
        for (uint32_t k = 0; k < n && k < 64; k++)
            memcpy(pts[k], v[k].position, sizeof pts[k]);
        raster_polygon(&cam, (const double(*)[3])pts, n, (int)src, bsp_ids, NULL);
    }
    int covered = 0, differ = 0;
    for (int i = 0; i < W * H; i++) {
        if (zb_ids[i] >= 0 || bsp_ids[i] >= 0)
            covered++;
        if (zb_ids[i] != bsp_ids[i])
            differ++;
    }
    /* the check can fail: the same fragments painted front to back differ */
    for (int i = 0; i < W * H; i++)
        bsp_ids[i] = -1;
    for (uint32_t i = count; i-- > 0;) {
        uint32_t n, src;
        const geo_poly_vertex *v = geo_bsp_fragment(b, order[i], &n, &src);
        for (uint32_t k = 0; k < n && k < 64; k++)
            memcpy(pts[k], v[k].position, sizeof pts[k]);
        raster_polygon(&cam, (const double(*)[3])pts, n, (int)src, bsp_ids, NULL);
    }
    int reversed_differ = 0;
    for (int i = 0; i < W * H; i++)
        reversed_differ += zb_ids[i] != bsp_ids[i];
    print_message("reversed order: %d pixels differ\n", reversed_differ);
    assert_true(reversed_differ > covered / 10);
    free(order);
    free(zb_ids);
    free(bsp_ids);
    free(depth);
    geo_bsp_destroy(b);
    assert_true(covered > W * H / 20);
    double fraction = (double)differ / (W * H);
    print_message("painter vs z-buffer: %d of %d pixels differ (%.4f%%), %d covered\n", differ, W * H,
                  fraction * 100, covered);
    return fraction;
}

static void test_painter_order(void **state)
{
    (void)state;
    geo_mesh *m = scene();
    double eye[3] = {0.5, 0.7, 7}, target[3] = {0, 0, 0};
    assert_true(painter_vs_zbuffer(m, eye, target) <= 0.001);
    double eye2[3] = {-6, -2, -3};
    assert_true(painter_vs_zbuffer(m, eye2, target) <= 0.001);
    geo_mesh_destroy(m);
    geo_mesh *e = load_cgal("elephant.off");
    if (e) {
        geo_bounds bb;
        geo_mesh_bounds(e, &bb);
        double t3[3] = {bb.center[0], bb.center[1], bb.center[2]};
        double eye3[3] = {t3[0] + 1.2 * bb.radius, t3[1] + 0.5 * bb.radius, t3[2] + 1.6 * bb.radius};
        assert_true(painter_vs_zbuffer(e, eye3, t3) <= 0.001);
        geo_mesh_destroy(e);
    }
}

static void test_front_to_back_and_culling(void **state)
{
    (void)state;
    geo_mesh *m = scene();
    geo_bsp *b;
    assert_geo_ok(geo_bsp_build(m, NULL, &b, NULL));
    uint32_t n = geo_bsp_fragment_count(b), c1, c2, c3;
    uint32_t *o1 = malloc(n * 4), *o2 = malloc(n * 4), *o3 = malloc(n * 4);
    double eye[3] = {0.3, 0.2, 6};
    assert_geo_ok(geo_bsp_order(b, eye, false, NULL, o1, &c1));
    assert_geo_ok(geo_bsp_order(b, eye, true, NULL, o2, &c2));
    assert_int_equal(c1, n);
    assert_int_equal(c2, n);
    for (uint32_t i = 0; i < n; i++)
        assert_int_equal(o1[i], o2[n - 1 - i]);
    /* a frustum box around x in [0.5, 2], y in [-2, 2], z in [-2, 2]: fragments
     * skipped must lie wholly outside it */
    double lo[3] = {0.5, -2, -2}, hi[3] = {2, 2, 2}, corners[8][3];
    for (int c = 0; c < 8; c++)
        for (int k = 0; k < 3; k++)
            corners[c][k] = (c >> k) & 1 ? hi[k] : lo[k];
    assert_geo_ok(geo_bsp_order(b, eye, false, (const double(*)[3])corners, o3, &c3));
    assert_true(c3 < n);
    assert_true(c3 > 0);
    char *kept = calloc(n, 1);
    for (uint32_t i = 0; i < c3; i++)
        kept[o3[i]] = 1;
    uint32_t inside_kept = 0;
    for (uint32_t f = 0; f < n; f++) {
        uint32_t cn;
        const geo_poly_vertex *v = geo_bsp_fragment(b, f, &cn, NULL);
        bool any_inside = false;
        for (uint32_t i = 0; i < cn; i++) {
            bool in = true;
            for (int k = 0; k < 3; k++)
                in = in && v[i].position[k] > lo[k] && v[i].position[k] < hi[k];
            any_inside = any_inside || in;
        }
        if (any_inside) {
            assert_true(kept[f]);
            inside_kept++;
        }
    }
    assert_true(inside_kept > 0);
    free(kept);
    free(o1);
    free(o2);
    free(o3);
    geo_bsp_destroy(b);
    geo_mesh_destroy(m);
}

/* Inside test by ray parity (+x ray, slightly tilted to avoid edges). */
static bool inside_by_rays(const geo_mesh *m, const double p[3])
{
    double dir[3] = {1, 0.000123, 0.000457};
    int hits = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t n = geo_mesh_face_size(m, f);
        double a[3], b[3], d[3];
        for (int k = 0; k < 3; k++)
            a[k] = m->positions[3 * c[0] + k];
        for (uint32_t i = 1; i + 1 < n; i++) {
            for (int k = 0; k < 3; k++) {
                b[k] = m->positions[3 * c[i] + k];
                d[k] = m->positions[3 * c[i + 1] + k];
            }
            double t, u, v;
            if (geo_ray_triangle_intersect(p, dir, a, b, d, &t, &u, &v) && t > 0)
                hits++;
        }
    }
    return hits % 2 == 1;
}

static void test_classify_point(void **state)
{
    (void)state;
    geo_mesh *m = load_cgal("elephant.off");
    if (!m) {
        skip();
        return;
    }
    geo_bsp *b;
    assert_geo_ok(geo_bsp_build(m, NULL, &b, NULL));
    geo_bounds bb;
    geo_mesh_bounds(m, &bb);
    uint64_t seed = 99;
    int inside = 0, mismatches = 0, total = 400;
    for (int i = 0; i < total; i++) {
        double p[3];
        for (int k = 0; k < 3; k++) {
            seed = seed * 6364136223846793005ull + 1442695040888963407ull;
            p[k] = bb.min[k] + (bb.max[k] - bb.min[k]) * ((seed >> 11) * (1.0 / 9007199254740992.0));
        }
        geo_side s = geo_bsp_classify_point(b, p);
        if (s == GEO_SIDE_ON)
            continue;
        bool in = inside_by_rays(m, p);
        inside += in;
        if (in != (s == GEO_SIDE_BACK))
            mismatches++;
    }
    print_message("classify: %d of %d sample points inside, %d mismatches\n", inside, total, mismatches);
    assert_true(inside > 10);
    assert_int_equal(mismatches, 0);
    geo_bsp_destroy(b);
    geo_mesh_destroy(m);
}

static void test_limits_and_bad_input(void **state)
{
    (void)state;
    geo_mesh *m = scene();
    geo_bsp *b;
    geo_bsp_options o = geo_bsp_options_default();
    o.memory_limit = 64 * 1024;
    assert_int_equal(geo_bsp_build(m, &o, &b, NULL), GEO_ERR_LIMIT);
    assert_null(b);
    assert_non_null(strstr(geo_last_error(), "memory limit"));
    o = geo_bsp_options_default();
    o.max_depth = 3;
    assert_int_equal(geo_bsp_build(m, &o, &b, NULL), GEO_ERR_LIMIT);
    assert_non_null(strstr(geo_last_error(), "depth"));
    /* degenerate faces dropped and counted; NaN rejected with the vertex */
    uint32_t first;
    assert_geo_ok(geo_mesh_add_vertices(m, 3, &first));
    for (int i = 0; i < 9; i++)
        m->positions[3 * first + i] = (float)(i / 3); /* collinear: (0,0,0) (1,1,1) (2,2,2) */
    uint32_t face[3] = {first, first + 1, first + 2};
    assert_geo_ok(geo_mesh_add_face(m, face, 3));
    geo_bsp_stats st;
    assert_geo_ok(geo_bsp_build(m, NULL, &b, &st));
    assert_int_equal(st.degenerate, 1);
    assert_int_equal(st.input_polygons, 300);
    geo_bsp_destroy(b);
    /* a twisted quad is triangulated first, counted, and kept whole */
    uint32_t q0;
    assert_geo_ok(geo_mesh_add_vertices(m, 4, &q0));
    float twisted[12] = {5, 5, 5, 6, 5, 5, 6, 6, 5.5f, 5, 6, 5};
    memcpy(m->positions + 3 * q0, twisted, sizeof twisted);
    uint32_t quad[4] = {q0, q0 + 1, q0 + 2, q0 + 3};
    assert_geo_ok(geo_mesh_add_face(m, quad, 4));
    assert_geo_ok(geo_bsp_build(m, NULL, &b, &st));
    assert_int_equal(st.nonplanar, 1);
    assert_int_equal(st.input_polygons, 302);
    double twisted_area = 0;
    for (uint32_t f = 0; f < geo_bsp_fragment_count(b); f++) {
        uint32_t n, src;
        const geo_poly_vertex *v = geo_bsp_fragment(b, f, &n, &src);
        if (src == m->face_count - 1)
            twisted_area += poly_area(v, n);
    }
    assert_true(twisted_area > 1.0 && twisted_area < 1.2);
    geo_bsp_destroy(b);
    m->positions[3 * first + 1] = NAN;
    assert_int_equal(geo_bsp_build(m, NULL, &b, &st), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "vertex"));
    geo_mesh_destroy(m);
}

/* Centres the mesh at the origin and scales it to unit bounding radius,
 * then moves it by `offset`. */
static void normalise(geo_mesh *m, const float offset[3])
{
    geo_bounds b;
    geo_mesh_bounds(m, &b);
    float s = 1.0f / b.radius;
    float mat[16] = {s, 0, 0, 0, 0, s, 0, 0, 0, 0, s, 0,
                     -b.center[0] * s + offset[0], -b.center[1] * s + offset[1], -b.center[2] * s + offset[2], 1};
    assert_geo_ok(geo_mesh_transform(m, mat));
}

static double csg_volume(geo_csg_op op, const geo_mesh *a, const geo_mesh *b, geo_csg_backend backend,
                         bool *unsupported)
{
    geo_csg_options o;
    memset(&o, 0, sizeof o);
    o.backend = backend;
    geo_mesh *out;
    geo_csg_stats st;
    geo_status s = geo_csg(op, a, b, &o, &out, &st);
    if (s == GEO_ERR_UNSUPPORTED) {
        *unsupported = true;
        return 0;
    }
    assert_geo_ok(s);
    /* a closed, consistently oriented 2-manifold, whichever the backend */
    geo_mesh_report r;
    assert_geo_ok(geo_mesh_validate(out, &r));
    if (r.boundary_edges || r.nonmanifold_edges || r.inconsistent_edges)
        print_message("%s (%s): %llu boundary, %llu non-manifold, %llu inconsistent edges\n", geo_csg_op_name(op),
                      geo_csg_backend_name(backend), (unsigned long long)r.boundary_edges,
                      (unsigned long long)r.nonmanifold_edges, (unsigned long long)r.inconsistent_edges);
    assert_int_equal(r.boundary_edges, 0);
    assert_int_equal(r.nonmanifold_edges, 0);
    assert_int_equal(r.inconsistent_edges, 0);
    /* an independent volume: the result's own faces by the divergence theorem */
    double v = geo_mesh_volume(out);
    assert_float_equal(v, st.volume_out, 1e-9 * fabs(v) + 1e-12);
    geo_mesh_destroy(out);
    return v;
}

static void check_pair(const char *na, const char *nb, const float offset_b[3], const geo_csg_op *ops, int nops)
{
    geo_mesh *a = load_cgal(na), *b = load_cgal(nb);
    if (!a || !b) {
        geo_mesh_destroy(a);
        geo_mesh_destroy(b);
        skip();
        return;
    }
    float zero[3] = {0, 0, 0};
    if (offset_b) {
        normalise(a, zero);
        normalise(b, offset_b);
    }
    double va = geo_mesh_volume(a), vb = geo_mesh_volume(b);
    double v_union = -1, v_inter = -1;
    for (int k = 0; k < nops; k++) {
        bool unsupported = false;
        double bsp = csg_volume(ops[k], a, b, GEO_CSG_BSP, &unsupported);
        double cgal = csg_volume(ops[k], a, b, GEO_CSG_CGAL, &unsupported);
        if (ops[k] == GEO_CSG_UNION)
            v_union = bsp;
        if (ops[k] == GEO_CSG_INTERSECTION)
            v_inter = bsp;
        /* the operation did something: strictly between the trivial answers */
        assert_true(bsp > 0);
        if (ops[k] == GEO_CSG_UNION)
            assert_true(bsp > fmax(va, vb) * 1.001 && bsp < (va + vb) * 0.999);
        else
            assert_true(bsp < fmin(va, vb) * 0.999 || ops[k] == GEO_CSG_DIFFERENCE);
        if (unsupported) {
            print_message("%s %s %s: bsp volume %.6g (cgal backend absent)\n", na, geo_csg_op_name(ops[k]), nb, bsp);
            continue;
        }
        double rel = fabs(bsp - cgal) / cgal;
        print_message("%s %s %s: bsp %.6g, cgal %.6g, relative difference %.2e\n", na, geo_csg_op_name(ops[k]), nb,
                      bsp, cgal, rel);
        assert_true(rel <= 1e-6);
    }
    if (v_union >= 0 && v_inter >= 0) /* inclusion-exclusion */
        assert_float_equal(v_union + v_inter, va + vb, 1e-3 * (va + vb));
    geo_mesh_destroy(a);
    geo_mesh_destroy(b);
}

/* csg.js's picture, as `geo demo` makes it: a cube of quads minus a UV
 * sphere of quads (not quite planar in floats) that pokes through every
 * face, so every cut leaves T-junctions. */
static void add_demo_cube(geo_mesh *m)
{
    uint32_t first;
    assert_geo_ok(geo_mesh_add_vertices(m, 8, &first));
    for (int i = 0; i < 8; i++)
        for (int k = 0; k < 3; k++)
            m->positions[3 * (first + i) + k] = (i >> k) & 1 ? 1.0f : -1.0f;
    static const uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                         {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (int f = 0; f < 6; f++)
        assert_geo_ok(geo_mesh_add_face(m, quads[f], 4));
}

static void add_demo_sphere(geo_mesh *m, float r, int rings, int segments)
{
    uint32_t first, count = 2 + (uint32_t)(rings - 1) * (uint32_t)segments;
    assert_geo_ok(geo_mesh_add_vertices(m, count, &first));
    float *p = m->positions;
    p[0] = p[1] = 0, p[2] = r;
    for (int i = 1; i < rings; i++)
        for (int j = 0; j < segments; j++) {
            double th = 3.14159265358979323846 * i / rings, ph = 2 * 3.14159265358979323846 * j / segments;
            float *q = p + 3 * (1 + (i - 1) * segments + j);
            q[0] = r * (float)(sin(th) * cos(ph));
            q[1] = r * (float)(sin(th) * sin(ph));
            q[2] = r * (float)cos(th);
        }
    uint32_t south = count - 1, n = (uint32_t)segments;
    p[3 * south] = p[3 * south + 1] = 0, p[3 * south + 2] = -r;
    for (uint32_t j = 0; j < n; j++) {
        uint32_t t[3] = {0, 1 + j, 1 + (j + 1) % n};
        assert_geo_ok(geo_mesh_add_face(m, t, 3));
    }
    for (uint32_t i = 1; i + 1 < (uint32_t)rings; i++)
        for (uint32_t j = 0; j < n; j++) {
            uint32_t a = 1 + (i - 1) * n + j, b = 1 + (i - 1) * n + (j + 1) % n;
            uint32_t q[4] = {a, a + n, b + n, b};
            assert_geo_ok(geo_mesh_add_face(m, q, 4));
        }
    for (uint32_t j = 0; j < n; j++) {
        uint32_t a = 1 + ((uint32_t)rings - 2) * n + j, b = 1 + ((uint32_t)rings - 2) * n + (j + 1) % n;
        uint32_t t[3] = {a, south, b};
        assert_geo_ok(geo_mesh_add_face(m, t, 3));
    }
}

static void scale_mesh(geo_mesh *m, float s, const float offset[3])
{
    float mat[16] = {s, 0, 0, 0, 0, s, 0, 0, 0, 0, s, 0, offset[0], offset[1], offset[2], 1};
    assert_geo_ok(geo_mesh_transform(m, mat));
}

/* check_ops: every operation closed (csg_volume checks), the volume within
 * 1e-6 of CGAL's where it is built, and of `expected` (one per operation,
 * < 0: none) in any build. */
static void check_ops(const char *what, const geo_mesh *a, const geo_mesh *b, const double expected[3])
{
    for (int op = GEO_CSG_UNION; op <= GEO_CSG_DIFFERENCE; op++) {
        bool unsupported = false;
        double bsp = csg_volume((geo_csg_op)op, a, b, GEO_CSG_BSP, &unsupported);
        double cgal = csg_volume((geo_csg_op)op, a, b, GEO_CSG_CGAL, &unsupported);
        if (expected && expected[op] >= 0)
            assert_float_equal(bsp, expected[op], 1e-6 * expected[op]);
        if (unsupported) {
            print_message("%s %s: bsp volume %.9g (cgal backend absent)\n", what, geo_csg_op_name((geo_csg_op)op),
                          bsp);
            continue;
        }
        print_message("%s %s: bsp %.9g, cgal %.9g, relative difference %.2e\n", what,
                      geo_csg_op_name((geo_csg_op)op), bsp, cgal, fabs(bsp - cgal) / cgal);
        assert_float_equal(bsp, cgal, 1e-6 * cgal);
    }
}

static void test_csg_closed(void **state)
{
    (void)state;
    geo_mesh *cube, *sphere;
    assert_geo_ok(geo_mesh_create(NULL, &cube));
    assert_geo_ok(geo_mesh_create(NULL, &sphere));
    add_demo_cube(cube);
    add_demo_sphere(sphere, 1.3f, 12, 24);
    check_ops("demo cube, sphere", cube, sphere, NULL);
    /* box minus box, no face shared: 8 + 1 - overlap, overlap, 8 - overlap */
    geo_mesh *small;
    assert_geo_ok(geo_mesh_copy(cube, &small));
    const float at[3] = {0.9f, 0.8f, 0.7f};
    scale_mesh(small, 0.5f, at);
    double overlap = (1.0 - 0.4) * (1.0 - 0.3) * (1.0 - 0.2);
    const double boxes[3] = {8 + 1 - overlap, overlap, 8 - overlap};
    check_ops("cube, small cube", cube, small, boxes);
    geo_mesh_destroy(small);
    geo_mesh_destroy(cube);
    geo_mesh_destroy(sphere);
}

/* Scale ratios up to 1e6 come out right; 1e-30 against 1 is refused, with
 * the cgal backend named, never answered wrongly. */
static void test_csg_scale(void **state)
{
    (void)state;
    geo_shape_options so = geo_shape_options_default();
    so.level = 2;
    geo_mesh *sphere, *box, *tiny;
    assert_geo_ok(geo_shape_create(GEO_SHAPE_ICOSPHERE, &so, &sphere));
    geo_mesh_drop_attributes(sphere, GEO_ATTR_NORMAL | GEO_ATTR_UV | GEO_ATTR_COLOR);
    double vs = geo_mesh_volume(sphere);
    const float centre[3] = {0.01f, 0.02f, 0.03f};
    for (int e = 2; e <= 6; e += 2) {
        so = geo_shape_options_default();
        assert_geo_ok(geo_shape_create(GEO_SHAPE_BOX, &so, &box));
        geo_mesh_drop_attributes(box, GEO_ATTR_NORMAL | GEO_ATTR_UV | GEO_ATTR_COLOR);
        float side = powf(10.0f, (float)-e);
        scale_mesh(box, side, centre);
        double vb = geo_mesh_volume(box);
        /* the box is inside: union = sphere, intersection = box, difference = sphere - box */
        const double expected[3] = {vs, vb, vs - vb};
        char what[64];
        snprintf(what, sizeof what, "unit sphere, box 1e-%d", e);
        check_ops(what, sphere, box, expected);
        geo_mesh_destroy(box);
    }
    assert_geo_ok(geo_mesh_create(NULL, &tiny));
    uint32_t first;
    assert_geo_ok(geo_mesh_add_vertices(tiny, 4, &first));
    memset(tiny->positions, 0, 12 * sizeof(float));
    tiny->positions[3] = tiny->positions[7] = tiny->positions[11] = 1e-30f;
    static const uint32_t tris[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    for (int f = 0; f < 4; f++)
        assert_geo_ok(geo_mesh_add_face(tiny, tris[f], 3));
    geo_mesh *out = (geo_mesh *)1;
    assert_int_equal(geo_csg(GEO_CSG_DIFFERENCE, tiny, sphere, NULL, &out, NULL), GEO_ERR_LIMIT);
    assert_null(out);
    assert_non_null(strstr(geo_last_error(), "--backend cgal"));
    geo_mesh_destroy(tiny);
    geo_mesh_destroy(sphere);
}

static void test_csg_volumes(void **state)
{
    (void)state;
    /* CGAL's own corefinement example pair, the elephant against a shifted
     * copy of itself, and two meshes that overlap where the files put them */
    const geo_csg_op two[] = {GEO_CSG_UNION, GEO_CSG_INTERSECTION};
    check_pair("blobby.off", "eight.off", NULL, two, 2);
    const float shift[3] = {0.35f, 0.1f, 0.05f};
    const geo_csg_op diff[] = {GEO_CSG_DIFFERENCE};
    check_pair("elephant.off", "elephant.off", shift, diff, 1);
    const geo_csg_op inter[] = {GEO_CSG_INTERSECTION};
    check_pair("knot1.off", "dino.off", NULL, inter, 1);
}

static void test_csg_bad_input(void **state)
{
    (void)state;
    geo_mesh *open = load_cgal("elephant-with-holes.off"), *closed = load_cgal("eight.off");
    if (!open || !closed) {
        geo_mesh_destroy(open);
        geo_mesh_destroy(closed);
        skip();
        return;
    }
    geo_mesh *out;
    assert_int_equal(geo_csg(GEO_CSG_UNION, open, closed, NULL, &out, NULL), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "A: mesh is not closed"));
    assert_null(out);
    assert_int_equal(geo_csg(GEO_CSG_UNION, closed, open, NULL, &out, NULL), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "B: mesh is not closed"));
    geo_mesh_destroy(open);
    geo_mesh_destroy(closed);
}

/* Every name maps back to its value; an unknown one is refused, *out left
 * alone, and the message lists the names that would have worked. */
static void test_names(void **state)
{
    (void)state;
    for (int v = GEO_BSP_BALANCED; v <= GEO_BSP_RANDOM; v++) {
        geo_bsp_strategy back = GEO_BSP_RANDOM;
        assert_int_equal(geo_bsp_strategy_from_name(geo_bsp_strategy_name((geo_bsp_strategy)v), &back), GEO_OK);
        assert_int_equal(back, v);
    }
    geo_bsp_strategy strategy = GEO_BSP_FIRST;
    assert_int_equal(geo_bsp_strategy_from_name("best", &strategy), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(strategy, GEO_BSP_FIRST);
    assert_string_equal(geo_last_error(), "unknown strategy 'best' (expected balanced, first or random)");
    for (int v = GEO_CSG_UNION; v <= GEO_CSG_DIFFERENCE; v++) {
        geo_csg_op back = GEO_CSG_UNION;
        assert_int_equal(geo_csg_op_from_name(geo_csg_op_name((geo_csg_op)v), &back), GEO_OK);
        assert_int_equal(back, v);
    }
    geo_csg_op op = GEO_CSG_UNION;
    assert_int_equal(geo_csg_op_from_name("xor", &op), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(op, GEO_CSG_UNION);
    assert_string_equal(geo_last_error(), "unknown operation 'xor' (expected union, intersection or difference)");
    geo_csg_backend backend = GEO_CSG_BSP;
    assert_int_equal(geo_csg_backend_from_name("cgal", &backend), GEO_OK);
    assert_int_equal(backend, GEO_CSG_CGAL);
    assert_string_equal(geo_csg_backend_name(backend), "cgal");
    assert_int_equal(geo_csg_backend_from_name("manifold", &backend), GEO_ERR_INVALID_ARGUMENT);
    assert_string_equal(geo_last_error(), "unknown backend 'manifold' (expected bsp or cgal)");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_build_strategies),
        cmocka_unit_test(test_painter_order),
        cmocka_unit_test(test_front_to_back_and_culling),
        cmocka_unit_test(test_classify_point),
        cmocka_unit_test(test_limits_and_bad_input),
        cmocka_unit_test(test_csg_closed),
        cmocka_unit_test(test_csg_scale),
        cmocka_unit_test(test_csg_volumes),
        cmocka_unit_test(test_csg_bad_input),
        cmocka_unit_test(test_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
