/* Polygon toolkit: planes, side tests, intersections, splitting and the
 * triangulation methods, checked against invariants (area, coverage,
 * orientation) and against earcut's own expected results on its fixtures. */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/polygon.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static char *read_text(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    if (buf && fread(buf, 1, (size_t)n, f) != (size_t)n) {
        free(buf);
        buf = NULL;
    }
    fclose(f);
    if (buf) {
        buf[n] = 0;
        *size = (size_t)n;
    }
    return buf;
}

/* The number stored under "section": { ... "name": value ... } in
 * expected.json, or `fallback`. */
static double expected_value(const char *json, const char *section, const char *name, double fallback)
{
    char key[128];
    snprintf(key, sizeof key, "\"%s\"", section);
    const char *s = strstr(json, key);
    if (!s)
        return fallback;
    const char *end = strchr(s, '}');
    snprintf(key, sizeof key, "\"%s\":", name);
    const char *p = strstr(s, key);
    if (!p || p > end)
        return fallback;
    return strtod(p + strlen(key), NULL);
}

/* ---- planes, side tests, intersections ---------------------------------- */

static void test_newell_plane(void **state)
{
    (void)state;
    /* a concave L in the plane z = 2 x + 1 (first three corners would do
     * too, but not if they were collinear: put a collinear triple first) */
    float pos[] = {0, 0, 1, 1, 0, 3, 2, 0, 5, 2, 1, 5, 1, 1, 3, 1, 2, 3, 0, 2, 1};
    geo_plane pl;
    assert_geo_ok(geo_plane_from_polygon(pos, NULL, 7, &pl));
    double expect[3] = {-2 / sqrt(5.0), 0, 1 / sqrt(5.0)};
    for (int k = 0; k < 3; k++)
        assert_float_equal(pl.n[k], expect[k], 1e-12);
    for (int i = 0; i < 7; i++) {
        double p[3] = {pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]};
        assert_float_equal(geo_plane_distance(&pl, p), 0, 1e-6);
    }
    double above[3] = {0, 0, 2}, below[3] = {0, 0, 0};
    assert_int_equal(geo_plane_classify_point(&pl, above, 1e-6), GEO_SIDE_FRONT);
    assert_int_equal(geo_plane_classify_point(&pl, below, 1e-6), GEO_SIDE_BACK);
    double near[3] = {0, 0, 1 + 1e-9};
    assert_int_equal(geo_plane_classify_point(&pl, near, geo_plane_tolerance(3.0)), GEO_SIDE_ON);
    float line[] = {0, 0, 0, 1, 1, 1, 2, 2, 2};
    assert_int_equal(geo_plane_from_polygon(line, NULL, 3, &pl), GEO_ERR_INVALID_DATA);
}

static void test_exact_orientation(void **state)
{
    (void)state;
    /* Points so nearly collinear that the double-precision determinant
     * gives the wrong answer or 0; the exact predicate must not. */
    double a[2] = {0.5, 0.5}, b[2] = {12, 12}, c[2] = {24, 24};
    geo_side s;
    geo_status st = geo_orient2d_exact(a, b, c, &s);
    if (st == GEO_ERR_UNSUPPORTED) {
        skip();
    }
    assert_geo_ok(st);
    assert_int_equal(s, GEO_SIDE_ON);
    double c2[2] = {24, nextafter(24.0, 25.0)};
    assert_geo_ok(geo_orient2d_exact(a, b, c2, &s));
    assert_int_equal(s, GEO_SIDE_FRONT);
    double p[3] = {0, 0, 0}, q[3] = {1, 0, 0}, r[3] = {0, 1, 0};
    double up[3] = {0.3, 0.3, 1e-300}, on[3] = {0.3, 0.3, 0};
    assert_geo_ok(geo_orient3d_exact(p, q, r, up, &s));
    assert_int_equal(s, GEO_SIDE_FRONT);
    assert_geo_ok(geo_orient3d_exact(p, q, r, on, &s));
    assert_int_equal(s, GEO_SIDE_ON);
}

static void test_intersections(void **state)
{
    (void)state;
    geo_plane pl = {{0, 0, 1}, -1}; /* z = 1 */
    double a[3] = {0, 0, 0}, b[3] = {2, 4, 4}, hit[3], mu;
    assert_true(geo_segment_plane_intersect(a, b, &pl, &mu, hit));
    assert_float_equal(mu, 0.25, 1e-15);
    assert_float_equal(hit[0], 0.5, 1e-15);
    assert_float_equal(hit[1], 1.0, 1e-15);
    double c[3] = {0, 0, 0.5};
    assert_false(geo_segment_plane_intersect(a, c, &pl, &mu, hit));

    double t0[3] = {0, 0, 0}, t1[3] = {1, 0, 0}, t2[3] = {0, 1, 0};
    double o[3] = {0.25, 0.25, 5}, d[3] = {0, 0, -1}, t, u, v;
    assert_true(geo_ray_triangle_intersect(o, d, t0, t1, t2, &t, &u, &v));
    assert_float_equal(t, 5, 1e-12);
    assert_float_equal(u, 0.25, 1e-12);
    assert_float_equal(v, 0.25, 1e-12);
    double o2[3] = {0.75, 0.75, 5};
    assert_false(geo_ray_triangle_intersect(o2, d, t0, t1, t2, &t, &u, &v));
    double d2[3] = {0, 0, 1};
    assert_false(geo_ray_triangle_intersect(o, d2, t0, t1, t2, &t, &u, &v)); /* behind the origin */

    double center[3] = {0, 0, 0}, po[3] = {-5, 0.6, 0}, dir[3] = {2, 0, 0}, m[2];
    assert_int_equal(geo_line_sphere_intersect(po, dir, center, 1.0, m), 2);
    /* x = -5 + 2 mu = ±0.8 */
    assert_float_equal(m[0], 2.1, 1e-12);
    assert_float_equal(m[1], 2.9, 1e-12);
    double far[3] = {-5, 2, 0};
    assert_int_equal(geo_line_sphere_intersect(far, dir, center, 1.0, m), 0);
}

static double poly_area3(const geo_poly_vertex *p, uint32_t n, const double axis[3])
{
    double s[3] = {0, 0, 0};
    for (uint32_t i = 0; i < n; i++) {
        const double *a = p[i].position, *b = p[(i + 1) % n].position;
        s[0] += a[1] * b[2] - a[2] * b[1];
        s[1] += a[2] * b[0] - a[0] * b[2];
        s[2] += a[0] * b[1] - a[1] * b[0];
    }
    return 0.5 * (s[0] * axis[0] + s[1] * axis[1] + s[2] * axis[2]);
}

static void test_polygon_split(void **state)
{
    (void)state;
    /* concave "U" in z = 0, split by x = 1.5: both arms are cut */
    double xy[][2] = {{0, 0}, {3, 0}, {3, 3}, {2, 3}, {2, 1}, {1, 1}, {1, 3}, {0, 3}};
    geo_poly_vertex poly[8];
    memset(poly, 0, sizeof poly);
    for (int i = 0; i < 8; i++) {
        poly[i].position[0] = xy[i][0];
        poly[i].position[1] = xy[i][1];
        poly[i].uv[0] = (float)xy[i][0] / 3;
        poly[i].uv[1] = (float)xy[i][1] / 3;
        poly[i].normal[2] = 1;
        poly[i].color[0] = (float)xy[i][0] / 3;
    }
    geo_plane pl = {{1, 0, 0}, -1.5};
    geo_poly_vertex front[16], back[16];
    uint32_t nf, nb;
    geo_split_result r = geo_polygon_split(poly, 8, &pl, 1e-9, NULL, front, &nf, back, &nb);
    assert_int_equal(r, GEO_SPLIT_SPANNING);
    double z[3] = {0, 0, 1};
    double total = poly_area3(poly, 8, z);
    assert_float_equal(total, 7.0, 1e-12);
    assert_float_equal(poly_area3(front, nf, z) + poly_area3(back, nb, z), total, 1e-12);
    assert_float_equal(poly_area3(back, nb, z), 1.5 * 3 - 0.5 * 2, 1e-12);
    for (uint32_t i = 0; i < nf; i++) {
        assert_true(front[i].position[0] >= 1.5 - 1e-12);
        /* attributes interpolated linearly: uv = position / 3 */
        assert_float_equal(front[i].uv[0], front[i].position[0] / 3, 1e-6);
        assert_float_equal(front[i].color[0], front[i].position[0] / 3, 1e-6);
        assert_float_equal(front[i].normal[2], 1, 1e-6);
    }
    for (uint32_t i = 0; i < nb; i++)
        assert_true(back[i].position[0] <= 1.5 + 1e-12);

    /* a plane through a corner and an edge: no duplicate, no sliver */
    geo_plane through = {{1, 0, 0}, -1}; /* x = 1 passes through corners 5 and 6 */
    r = geo_polygon_split(poly, 8, &through, 1e-9, NULL, front, &nf, back, &nb);
    assert_int_equal(r, GEO_SPLIT_SPANNING);
    assert_float_equal(poly_area3(back, nb, z), 2.0 + 1.0, 1e-12);
    assert_float_equal(poly_area3(front, nf, z), 4.0, 1e-12);
    for (uint32_t i = 0; i < nf; i++) {
        const double *p = front[i].position, *q = front[(i + 1) % nf].position;
        assert_false(p[0] == q[0] && p[1] == q[1] && p[2] == q[2]);
    }
    /* coplanar: goes to the side its normal faces */
    geo_plane zplane = {{0, 0, -1}, 0};
    r = geo_polygon_split(poly, 8, &zplane, 1e-9, NULL, front, &nf, back, &nb);
    assert_int_equal(r, GEO_SPLIT_COPLANAR_BACK);
    assert_int_equal(nb, 8);
    assert_int_equal(nf, 0);
}

/* ---- triangulation -------------------------------------------------------- */

static double signed_tri_area(const double *xy, const uint32_t *t)
{
    const double *a = xy + 2 * t[0], *b = xy + 2 * t[1], *c = xy + 2 * t[2];
    return 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

/* Even-odd point-in-polygon over all rings. */
static bool inside_rings(const geo_polygon2d *p, double x, double y)
{
    bool in = false;
    for (uint32_t r = 0; r < p->ring_count; r++) {
        uint32_t s = p->ring_offsets[r], e = p->ring_offsets[r + 1];
        for (uint32_t i = s, j = e - 1; i < e; j = i++) {
            double xi = p->xy[2 * i], yi = p->xy[2 * i + 1], xj = p->xy[2 * j], yj = p->xy[2 * j + 1];
            if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi)
                in = !in;
        }
    }
    return in;
}

static void check_triangulation(const geo_polygon2d *poly, geo_triangulate_method method, double max_dev)
{
    geo_triangulate_options o = {.method = method};
    geo_triangulation t;
    geo_triangulate_stats st;
    assert_geo_ok(geo_polygon2d_triangulate(poly, &o, &t, &st));
    assert_int_equal(st.triangles, t.triangle_count);
    assert_true(st.deviation <= max_dev);
    /* counter-clockwise, and every triangle centroid inside the polygon */
    for (uint32_t k = 0; k < t.triangle_count; k++) {
        assert_true(signed_tri_area(t.points, t.triangles + 3 * k) >= 0);
        const double *a = t.points + 2 * t.triangles[3 * k], *b = t.points + 2 * t.triangles[3 * k + 1],
                     *c = t.points + 2 * t.triangles[3 * k + 2];
        if (signed_tri_area(t.points, t.triangles + 3 * k) > 1e-9)
            assert_true(inside_rings(poly, (a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3));
    }
    geo_triangulation_free(&t);
}

static void test_methods_simple_polygons(void **state)
{
    (void)state;
    /* a comb (many concave corners), clockwise on input */
    double comb[2 * 12];
    double pts[][2] = {{0, 0}, {0, 4}, {1, 4}, {1, 1}, {2, 1}, {2, 4}, {3, 4}, {3, 1}, {4, 1}, {4, 4}, {5, 4}, {5, 0}};
    for (int i = 0; i < 12; i++) {
        comb[2 * i] = pts[i][0];
        comb[2 * i + 1] = pts[i][1];
    }
    uint32_t off[2] = {0, 12};
    geo_polygon2d poly = {comb, off, 1};
    assert_float_equal(geo_polygon2d_area(&poly), 5 * 4 - 2 * 3, 1e-12);
    check_triangulation(&poly, GEO_TRIANGULATE_EAR, 0);
    check_triangulation(&poly, GEO_TRIANGULATE_VECTOR, 1e-12);
    geo_triangulate_options o = {.method = GEO_TRIANGULATE_EAR};
    geo_triangulation t;
    geo_triangulate_stats st;
    assert_geo_ok(geo_polygon2d_triangulate(&poly, &o, &t, &st));
    assert_int_equal(t.triangle_count, 10); /* n - 2 */
    geo_triangulation_free(&t);
    o.method = GEO_TRIANGULATE_VECTOR;
    assert_geo_ok(geo_polygon2d_triangulate(&poly, &o, &t, &st));
    /* cuts run corner to corner: a split point on an edge that another
     * piece shares would be a crack */
    assert_int_equal(st.steiner_points, 0);
    geo_triangulation_free(&t);
    if (geo_polygon2d_triangulate(&poly, &(geo_triangulate_options){.method = GEO_TRIANGULATE_CDT}, &t, &st) == GEO_OK) {
        assert_int_equal(t.triangle_count, 10);
        assert_true(st.deviation < 1e-15);
        geo_triangulation_free(&t);
    }

    /* convex hexagon, closed ring: fan gives n - 2 */
    double hex[14];
    for (int i = 0; i < 7; i++) {
        hex[2 * i] = cos(i * M_PI / 3);
        hex[2 * i + 1] = sin(i * M_PI / 3);
    }
    hex[12] = hex[0];
    hex[13] = hex[1];
    uint32_t hoff[2] = {0, 7};
    geo_polygon2d hp = {hex, hoff, 1};
    o.method = GEO_TRIANGULATE_FAN;
    assert_geo_ok(geo_polygon2d_triangulate(&hp, &o, &t, &st));
    assert_int_equal(t.triangle_count, 4);
    assert_true(st.deviation < 1e-12);
    geo_triangulation_free(&t);

    /* bad input */
    double nan_xy[6] = {0, 0, 1, NAN, 1, 1};
    uint32_t noff[2] = {0, 3};
    geo_polygon2d np = {nan_xy, noff, 1};
    assert_int_equal(geo_polygon2d_triangulate(&np, NULL, &t, &st), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "point 1"));
}

static void test_json_rings(void **state)
{
    (void)state;
    const char *text = "[[[0,0],[10,0],[10,10],[0,10],[0,0]],\n [[2,2],[2,4],[4,4],[4,2]]]";
    double *xy;
    uint32_t *off, rings;
    assert_geo_ok(geo_polygon2d_parse_json(text, strlen(text), "t.json", &xy, &off, &rings));
    assert_int_equal(rings, 2);
    assert_int_equal(off[1], 5);
    assert_int_equal(off[2], 9);
    geo_polygon2d p = {xy, off, rings};
    assert_float_equal(geo_polygon2d_area(&p), 96, 1e-12);
    check_triangulation(&p, GEO_TRIANGULATE_EAR, 0);
    free(xy);
    free(off);
    const char *bad = "[[[0,0],[1,0],\n[1]]]";
    assert_int_equal(geo_polygon2d_parse_json(bad, strlen(bad), "bad.json", &xy, &off, &rings),
                     GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "bad.json:2"));
    /* finite in double, past a float: refused at its line and column, not
     * later as a mesh vertex that no longer knows where it came from */
    const char *huge[] = {"[[[0,0],[1,0],\n [1e308,1]]]", "[[[0,0],[1,0],\n [1,-4e38]]]"};
    const char *where[] = {"big.json:2:3: coordinate 1e+308 is out of range", "big.json:2:5: coordinate -3.9999999999999999e+38 is out of range"};
    for (int k = 0; k < 2; k++) {
        assert_int_equal(geo_polygon2d_parse_json(huge[k], strlen(huge[k]), "big.json", &xy, &off, &rings),
                         GEO_ERR_INVALID_DATA);
        if (!strstr(geo_last_error(), where[k]))
            fail_msg("\"%s\" lacks \"%s\"", geo_last_error(), where[k]);
    }
    const char *edge = "[[[0,0],[3.4e38,0],[0,-3.4e38]]]";
    assert_geo_ok(geo_polygon2d_parse_json(edge, strlen(edge), "edge.json", &xy, &off, &rings));
    free(xy);
    free(off);
}


/* ---- polygon validity, for grading CDT ------------------------------------ */

typedef struct seg {
    double min_x, max_x;
    const double *a, *b;
} seg;

static int compare_segs(const void *pa, const void *pb)
{
    const seg *a = pa, *b = pb;
    return a->min_x < b->min_x ? -1 : a->min_x > b->min_x;
}

/* Exact when CGAL is in (the CDT test needs it anyway): a hole vertex a
 * hair outside the outline must count as a crossing. */
static int orient_sign(const double *a, const double *b, const double *c)
{
    geo_side s;
    if (geo_orient2d_exact(a, b, c, &s) == GEO_OK)
        return s == GEO_SIDE_FRONT ? 1 : s == GEO_SIDE_BACK ? -1 : 0;
    double v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    return (v > 0) - (v < 0);
}

static double ring_area(const geo_polygon2d *p, uint32_t r)
{
    double s = 0;
    uint32_t b = p->ring_offsets[r], e = p->ring_offsets[r + 1];
    for (uint32_t i = b, j = e - 1; i < e; j = i++)
        s += p->xy[2 * j] * p->xy[2 * i + 1] - p->xy[2 * i] * p->xy[2 * j + 1];
    return s / 2;
}

static bool inside_ring(const geo_polygon2d *p, uint32_t r, double x, double y)
{
    bool in = false;
    uint32_t s = p->ring_offsets[r], e = p->ring_offsets[r + 1];
    for (uint32_t i = s, j = e - 1; i < e; j = i++) {
        double xi = p->xy[2 * i], yi = p->xy[2 * i + 1], xj = p->xy[2 * j], yj = p->xy[2 * j + 1];
        if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi)
            in = !in;
    }
    return in;
}

/* What bounds a triangulation of a polygon whose rings cross: the
 * outline's own area (shoelace). A self-crossing outline's even-odd area
 * differs from that by its loops' area, but the fixtures' loops are small
 * next to their holes (the results cover 0.12 to 0.99996 of it). */
static double outline_bound(const geo_polygon2d *p)
{
    return fabs(ring_area(p, 0));
}

/* Every triangle of t inside the outline and outside every hole (even-odd
 * per ring, by its centroid): a result trimmed to the domain. */
static bool covered_in_domain(const geo_polygon2d *p, const geo_triangulation *t)
{
    for (uint32_t k = 0; k < t->triangle_count; k++) {
        const double *a = t->points + 2 * t->triangles[3 * k], *b = t->points + 2 * t->triangles[3 * k + 1],
                     *c = t->points + 2 * t->triangles[3 * k + 2];
        double x = (a[0] + b[0] + c[0]) / 3, y = (a[1] + b[1] + c[1]) / 3;
        if (!inside_ring(p, 0, x, y))
            return false;
        for (uint32_t r = 1; r < p->ring_count; r++)
            if (inside_ring(p, r, x, y))
                return false;
    }
    return true;
}

/* A polygon with holes is valid here when its outline has area, its area
 * (outline minus holes) is not vanishingly small, no two ring segments cross
 * properly (touching at vertices and shared edges are allowed: earcut's
 * fixtures are full of them), and every hole starts inside the outline and
 * outside the other holes. Those are the polygons whose even-odd area is
 * |outline| - sum |holes|. */
static bool polygon_is_valid(const geo_polygon2d *p)
{
    double outline = fabs(ring_area(p, 0));
    if (!(outline > 0) || geo_polygon2d_area(p) <= 1e-9 * outline)
        return false;
    uint32_t total = p->ring_offsets[p->ring_count];
    seg *segs = malloc((total + 1) * sizeof *segs);
    size_t n = 0;
    for (uint32_t r = 0; r < p->ring_count; r++) {
        uint32_t s = p->ring_offsets[r], e = p->ring_offsets[r + 1];
        for (uint32_t i = s, j = e - 1; i < e; j = i++) {
            const double *a = p->xy + 2 * j, *b = p->xy + 2 * i;
            if (a[0] == b[0] && a[1] == b[1])
                continue;
            segs[n++] = (seg){fmin(a[0], b[0]), fmax(a[0], b[0]), a, b};
        }
    }
    qsort(segs, n, sizeof *segs, compare_segs);
    bool ok = true;
    for (size_t i = 0; i < n && ok; i++)
        for (size_t j = i + 1; j < n && segs[j].min_x <= segs[i].max_x; j++) {
            const seg *s = &segs[i], *t = &segs[j];
            if (orient_sign(s->a, s->b, t->a) * orient_sign(s->a, s->b, t->b) < 0 &&
                orient_sign(t->a, t->b, s->a) * orient_sign(t->a, t->b, s->b) < 0) {
                ok = false;
                break;
            }
        }
    free(segs);
    for (uint32_t r = 1; r < p->ring_count && ok; r++) {
        uint32_t s = p->ring_offsets[r], e = p->ring_offsets[r + 1];
        if (e - s < 2)
            continue;
        /* midpoint of the first edge: off the outline's vertices */
        double x = (p->xy[2 * s] + p->xy[2 * s + 2]) / 2, y = (p->xy[2 * s + 1] + p->xy[2 * s + 3]) / 2;
        if (!inside_ring(p, 0, x, y))
            ok = false;
        for (uint32_t q = 1; q < p->ring_count && ok; q++)
            if (q != r && p->ring_offsets[q + 1] - p->ring_offsets[q] >= 3 && inside_ring(p, q, x, y) &&
                fabs(ring_area(p, q)) > 0)
                ok = false;
    }
    return ok;
}

static int compare_names(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Runs a method over every earcut fixture. */
static void run_fixtures(geo_triangulate_method method)
{
    char dirbuf[4096], expbuf[4096];
    const char *dir = test_shared_data("polygons/fixtures", dirbuf, sizeof dirbuf);
    const char *exp = test_shared_data("polygons/expected.json", expbuf, sizeof expbuf);
    if (!dir || !exp) {
        skip();
        return;
    }
    size_t esize;
    char *expected = read_text(exp, &esize);
    assert_non_null(expected);
    DIR *d = opendir(dir);
    assert_non_null(d);
    char *names[256];
    size_t count = 0;
    struct dirent *e;
    while ((e = readdir(d)) && count < 256) {
        size_t len = strlen(e->d_name);
        if (len > 5 && strcmp(e->d_name + len - 5, ".json") == 0)
            names[count++] = strdup(e->d_name);
    }
    closedir(d);
    qsort(names, count, sizeof names[0], compare_names);
    assert_int_equal(count, 59);
    int failures = 0, valid_count = 0;
    double worst = 0;
    for (size_t i = 0; i < count; i++) {
        char path[8192], id[256];
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        snprintf(id, sizeof id, "%.*s", (int)(strlen(names[i]) - 5), names[i]);
        size_t size;
        char *text = read_text(path, &size);
        assert_non_null(text);
        double *xy;
        uint32_t *off, rings;
        assert_geo_ok(geo_polygon2d_parse_json(text, size, path, &xy, &off, &rings));
        geo_polygon2d p = {xy, off, rings};
        geo_triangulate_options o = {.method = method};
        geo_triangulation t;
        geo_triangulate_stats st;
        geo_status s = geo_polygon2d_triangulate(&p, &o, &t, &st);
        double want_tris = expected_value(expected, "triangles", id, -1);
        double want_dev = expected_value(expected, "errors", id, 0);
        if (method == GEO_TRIANGULATE_EAR) {
            assert_geo_ok(s);
            /* degenerate fixtures (expected area 0 or known invalid) may give fewer */
            bool ok = st.triangles == (uint64_t)want_tris ||
                      (st.triangles < (uint64_t)want_tris && st.deviation <= want_dev);
            ok = ok && st.deviation <= want_dev;
            if (st.warning_count > 0) {
                /* Ring problems (bad-hole, issue142, simplified-us-border
                 * and the water fixtures have rings that cross, checked
                 * exactly; issue83 and issue107 a hole outside): earcut's
                 * count does not apply. Where rings cross, earcut's triangles
                 * reach across them, so with CGAL the result is CDT's
                 * trimmed to the domain, without it earcut's kept by their
                 * centroids; either way inside the outline, whose area
                 * bounds it. */
                ok = st.area_after <= outline_bound(&p) * (1 + 1e-12);
#ifdef GEO_HAVE_CGAL
                ok = ok && covered_in_domain(&p, &t);
                if (st.crossing_fallbacks)
                    ok = ok && st.fallback_method == GEO_TRIANGULATE_CDT;
#endif
            }
            if (!ok) {
                print_message("%s: %llu triangles (expected %.0f), deviation %g (allowed %g)\n", id,
                              (unsigned long long)st.triangles, want_tris, st.deviation, want_dev);
                failures++;
            }
            geo_triangulation_free(&t);
        } else {
            /* CDT: exact coverage on every valid polygon */
            if (s == GEO_ERR_UNSUPPORTED) {
                free(xy), free(off), free(text);
                for (size_t k = 0; k < count; k++)
                    free(names[k]);
                free(expected);
                skip();
                return;
            }
            bool valid = polygon_is_valid(&p);
            valid_count += valid;
            if (s != GEO_OK) {
                if (valid) {
                    print_message("%s: cdt failed: %s\n", id, geo_last_error());
                    failures++;
                }
            } else {
                if (valid)
                    worst = fmax(worst, st.deviation);
                if (valid && st.deviation > 0) {
                    print_message("%s: cdt deviation %g\n", id, st.deviation);
                    failures++;
                }
                geo_triangulation_free(&t);
            }
        }
        free(xy);
        free(off);
        free(text);
    }
    for (size_t i = 0; i < count; i++)
        free(names[i]);
    free(expected);
    if (method == GEO_TRIANGULATE_CDT) {
        print_message("cdt: %d of %zu fixtures are valid polygons, worst deviation %g\n", valid_count, count, worst);
        assert_true(valid_count >= 45);
    }
    assert_int_equal(failures, 0);
}

static void test_earcut_fixtures(void **state)
{
    (void)state;
    run_fixtures(GEO_TRIANGULATE_EAR);
}

static void test_cdt_fixtures(void **state)
{
    (void)state;
    run_fixtures(GEO_TRIANGULATE_CDT);
}

static void test_mesh_triangulate(void **state)
{
    (void)state;
    /* an L-shaped hexagon tilted in 3D plus a quad and a triangle */
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    double l[][2] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
    for (int i = 0; i < 6; i++) {
        double x = l[i][0], y = l[i][1];
        assert_geo_ok(geo_mesh_add_vertex(m, (float)x, (float)(y * 0.6), (float)(y * 0.8 + 0.5 * x), NULL));
    }
    uint32_t hexa[6] = {0, 1, 2, 3, 4, 5};
    assert_geo_ok(geo_mesh_add_face(m, hexa, 6));
    uint32_t tri[3] = {0, 1, 2};
    assert_geo_ok(geo_mesh_add_face(m, tri, 3));
    uint32_t degenerate[4] = {0, 1, 0, 1};
    assert_geo_ok(geo_mesh_add_face(m, degenerate, 4));
    double area = geo_mesh_area(m);
    for (int method = 0; method < 4; method++) {
        geo_mesh *c;
        assert_geo_ok(geo_mesh_copy(m, &c));
        geo_triangulate_options o = {.method = (geo_triangulate_method)method};
        geo_triangulate_stats st;
        geo_status s = geo_mesh_triangulate(c, &o, &st);
        if (s == GEO_ERR_UNSUPPORTED) {
            geo_mesh_destroy(c);
            continue;
        }
        assert_geo_ok(s);
        assert_true(geo_mesh_is_triangles(c));
        assert_int_equal(st.degenerate, 1);
        assert_true(fabs(geo_mesh_area(c) - area) <= 1e-6 * area);
        /* winding kept: every triangle's normal agrees with the face's */
        geo_plane ref, pl;
        assert_geo_ok(geo_plane_from_polygon(m->positions, hexa, 6, &ref));
        for (uint32_t f = 0; f < c->face_count; f++) {
            assert_geo_ok(geo_plane_from_polygon(c->positions, geo_mesh_face(c, f), 3, &pl));
            assert_true(pl.n[0] * ref.n[0] + pl.n[1] * ref.n[1] + pl.n[2] * ref.n[2] > 0.999);
        }
        if (method == GEO_TRIANGULATE_EAR)
            assert_int_equal(c->face_count, 4 + 1);
        geo_mesh_destroy(c);
    }
    geo_mesh_destroy(m);
}

/* Area of mesh faces: a planar concave face whose fan from corner 0 folds
 * over (so the fan area, 9, is not its area, 7), laid in a tilted plane;
 * every method must cover exactly its area, measured in space. */
static void test_mesh_triangulate_planar_area(void **state)
{
    (void)state;
    /* a U: 3 x 3 square less the 1 x 2 notch, starting inside the notch */
    double u[][2] = {{1, 1}, {1, 3}, {0, 3}, {0, 0}, {3, 0}, {3, 3}, {2, 3}, {2, 1}};
    const double U[3] = {0.6, 0, 0.8}, V[3] = {0, 1, 0}, O[3] = {5, -2, 1};
    for (int method = 0; method < 4; method++) {
        if (method == GEO_TRIANGULATE_FAN)
            continue; /* convex faces only */
        geo_mesh *m;
        assert_geo_ok(geo_mesh_create(NULL, &m));
        for (int i = 0; i < 8; i++) {
            float p[3];
            for (int k = 0; k < 3; k++)
                p[k] = (float)(O[k] + u[i][0] * U[k] + u[i][1] * V[k]);
            assert_geo_ok(geo_mesh_add_vertex(m, p[0], p[1], p[2], NULL));
        }
        uint32_t face[8] = {0, 1, 2, 3, 4, 5, 6, 7};
        assert_geo_ok(geo_mesh_add_face(m, face, 8));
        geo_triangulate_options o = {.method = (geo_triangulate_method)method};
        geo_triangulate_stats st;
        geo_status s = geo_mesh_triangulate(m, &o, &st);
        if (s == GEO_ERR_UNSUPPORTED) {
            geo_mesh_destroy(m);
            continue;
        }
        assert_geo_ok(s);
        assert_int_equal(st.nonplanar, 0);
        assert_true(fabs(st.area_before - 7) <= 1e-6 * 7);
        assert_true(st.deviation <= 1e-6);
        /* in space, by mesh.c's own triangle areas */
        assert_true(fabs(geo_mesh_area(m) - 7) <= 1e-6 * 7);
        assert_true(fabs(st.surface_area_after - 7) <= 1e-6 * 7);
        geo_mesh_destroy(m);
    }
}

/* A bent quad has two surfaces, one per diagonal; its vector area
 * (|(p2 - p0) x (p3 - p1)| / 2 for a quad) is the area every method must
 * cover on its best plane, and is below both surfaces. */
static void test_mesh_triangulate_nonplanar(void **state)
{
    (void)state;
    const double h = 0.4;
    const double q[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, h}, {0, 1, 0}};
    double d1[3], d2[3];
    for (int k = 0; k < 3; k++) {
        d1[k] = q[2][k] - q[0][k];
        d2[k] = q[3][k] - q[1][k];
    }
    double vx = d1[1] * d2[2] - d1[2] * d2[1], vy = d1[2] * d2[0] - d1[0] * d2[2], vz = d1[0] * d2[1] - d1[1] * d2[0];
    double vector_area = sqrt(vx * vx + vy * vy + vz * vz) / 2;
    /* diagonal 0-2: triangles (0,1,2), (0,2,3); diagonal 1-3: (0,1,3), (1,2,3) */
    double along02 = 0.5 * sqrt(1 + h * h) + 0.5 * sqrt(1 + h * h);
    double along13 = 0.5 + 0.5 * sqrt(1 + 2 * h * h);
    for (int method = 0; method < 4; method++) {
        geo_mesh *m;
        assert_geo_ok(geo_mesh_create(NULL, &m));
        for (int i = 0; i < 4; i++)
            assert_geo_ok(geo_mesh_add_vertex(m, (float)q[i][0], (float)q[i][1], (float)q[i][2], NULL));
        uint32_t face[4] = {0, 1, 2, 3};
        assert_geo_ok(geo_mesh_add_face(m, face, 4));
        geo_triangulate_options o = {.method = (geo_triangulate_method)method};
        geo_triangulate_stats st;
        geo_status s = geo_mesh_triangulate(m, &o, &st);
        if (s == GEO_ERR_UNSUPPORTED) {
            geo_mesh_destroy(m);
            continue;
        }
        assert_geo_ok(s);
        assert_int_equal(st.nonplanar, 1);
        assert_int_equal(m->face_count, 2);
        assert_true(fabs(st.area_before - vector_area) <= 1e-6 * vector_area);
        assert_true(vector_area < fmin(along02, along13));
        assert_true(st.deviation <= 1e-6);
        /* the surface is one of the two, as the output's own area says */
        double surface = geo_mesh_area(m);
        assert_true(fabs(surface - along02) <= 1e-6 || fabs(surface - along13) <= 1e-6);
        assert_true(fabs(st.surface_area_after - surface) <= 1e-6 * surface);
        assert_true(fabs(st.nonplanar_surface_area - surface) <= 1e-6 * surface);
        assert_true(fabs(st.nonplanar_area - vector_area) <= 1e-6 * vector_area);
        geo_mesh_destroy(m);
    }
}

/* Names and values agree both ways; an unknown name lists the valid ones. */
static void test_method_names(void **state)
{
    (void)state;
    for (int v = GEO_TRIANGULATE_EAR; v <= GEO_TRIANGULATE_VECTOR; v++) {
        geo_triangulate_method back = GEO_TRIANGULATE_EAR;
        assert_int_equal(
            geo_triangulate_method_from_name(geo_triangulate_method_name((geo_triangulate_method)v), &back), GEO_OK);
        assert_int_equal(back, v);
    }
    geo_triangulate_method m = GEO_TRIANGULATE_FAN;
    assert_int_equal(geo_triangulate_method_from_name("Ear", &m), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(m, GEO_TRIANGULATE_FAN);
    assert_string_equal(geo_last_error(), "unknown method 'Ear' (expected ear, cdt, fan or vector)");
}

static int compare_edge(const void *pa, const void *pb)
{
    uint64_t x = *(const uint64_t *)pa, y = *(const uint64_t *)pb;
    return x < y ? -1 : x > y;
}

/* The tiling invariants of a simple polygon's triangulation: no point
 * added on top of another, no flat or clockwise triangle, the polygon's
 * area covered, and exactly the polygon's n edges on the boundary (a crack
 * or a T-junction adds boundary edges). */
static void check_tiling(const double *xy, uint32_t n, geo_triangulate_method method)
{
    uint32_t off[2] = {0, n};
    geo_polygon2d poly = {xy, off, 1};
    geo_triangulate_options o = {.method = method};
    geo_triangulation t;
    geo_triangulate_stats st;
    assert_geo_ok(geo_polygon2d_triangulate(&poly, &o, &t, &st));
    assert_true(st.deviation < 1e-9);
    for (uint32_t i = n; i < t.point_count; i++)
        for (uint32_t j = 0; j < i; j++)
            assert_false(t.points[2 * i] == t.points[2 * j] && t.points[2 * i + 1] == t.points[2 * j + 1]);
    size_t ne = 3 * (size_t)t.triangle_count;
    uint64_t *edges = malloc(ne * sizeof *edges + 1);
    assert_non_null(edges);
    for (uint32_t k = 0; k < t.triangle_count; k++) {
        assert_true(signed_tri_area(t.points, t.triangles + 3 * k) > 0);
        for (int e = 0; e < 3; e++) {
            uint64_t a = t.triangles[3 * k + e], b = t.triangles[3 * k + (e + 1) % 3];
            edges[3 * k + e] = a < b ? a << 32 | b : b << 32 | a;
        }
    }
    qsort(edges, ne, sizeof *edges, compare_edge);
    size_t boundary = 0;
    for (size_t i = 0; i < ne;) {
        size_t j = i;
        while (j < ne && edges[j] == edges[i])
            j++;
        assert_true(j - i <= 2);
        boundary += j - i == 1;
        i = j;
    }
    assert_int_equal(boundary, n);
    free(edges);
    geo_triangulation_free(&t);
}

static void test_vector_method_tiles(void **state)
{
    (void)state;
    double xy[2 * 400];
    /* stars of 5..50 points, starting on a tip and off it */
    for (uint32_t k = 5; k <= 50; k++)
        for (int phase = 0; phase < 2; phase++) {
            for (uint32_t i = 0; i < 2 * k; i++) {
                double r = i % 2 ? 0.4 : 1.0, a = M_PI * i / k + phase * 0.3;
                xy[2 * i] = r * cos(a);
                xy[2 * i + 1] = r * sin(a);
            }
            check_tiling(xy, 2 * k, GEO_TRIANGULATE_VECTOR);
            check_tiling(xy, 2 * k, GEO_TRIANGULATE_EAR);
        }
    /* combs of 2..60 teeth, both windings */
    for (uint32_t teeth = 2; teeth <= 60; teeth += 3) {
        uint32_t n = 0;
        xy[2 * n] = 0, xy[2 * n + 1] = 0, n++;
        xy[2 * n] = 2.0 * teeth - 1, xy[2 * n + 1] = 0, n++;
        for (int i = (int)teeth - 1; i >= 0; i--) {
            xy[2 * n] = 2.0 * i + 1, xy[2 * n + 1] = 5, n++;
            xy[2 * n] = 2.0 * i, xy[2 * n + 1] = 5, n++;
            if (i > 0) {
                xy[2 * n] = 2.0 * i, xy[2 * n + 1] = 1, n++;
                xy[2 * n] = 2.0 * i - 1, xy[2 * n + 1] = 1, n++;
            }
        }
        check_tiling(xy, n, GEO_TRIANGULATE_VECTOR);
        for (uint32_t i = 0; i < n / 2; i++)
            for (int c = 0; c < 2; c++) {
                double tmp = xy[2 * i + c];
                xy[2 * i + c] = xy[2 * (n - 1 - i) + c];
                xy[2 * (n - 1 - i) + c] = tmp;
            }
        check_tiling(xy, n, GEO_TRIANGULATE_VECTOR);
    }
    /* random star-shaped (so simple) polygons: sorted angles, random radii */
    uint32_t seed = 12345;
    for (int round = 0; round < 200; round++) {
        uint32_t n = 3 + round % 60;
        double angle = 0;
        for (uint32_t i = 0; i < n; i++) {
            seed = seed * 1664525u + 1013904223u;
            double r = 0.2 + (seed >> 8) / 16777216.0;
            angle = 2 * M_PI * i / n;
            xy[2 * i] = r * cos(angle);
            xy[2 * i + 1] = r * sin(angle);
        }
        check_tiling(xy, n, GEO_TRIANGULATE_VECTOR);
    }
}

/* ---- ring problems: crossings, holes outside or nested ------------------- */

static double shoelace(const double *xy, uint32_t n)
{
    double s = 0;
    for (uint32_t i = 0, j = n - 1; i < n; j = i++)
        s += xy[2 * j] * xy[2 * i + 1] - xy[2 * i] * xy[2 * j + 1];
    return fabs(s) / 2;
}

typedef struct ring_case {
    const char *name, *json;
    const char *warning; /* a substring of the first warning; NULL: a valid polygon */
    bool crossing;       /* rings cross: exact only by CDT (CGAL) */
    double area;         /* the domain's area, by the shoelace formula below */
} ring_case;

static void check_ring_case(const ring_case *c, geo_triangulate_method method)
{
    double *xy;
    uint32_t *off, rings;
    assert_geo_ok(geo_polygon2d_parse_json(c->json, strlen(c->json), c->name, &xy, &off, &rings));
    geo_polygon2d p = {xy, off, rings};
    geo_triangulate_options o = {.method = method};
    geo_triangulation t;
    geo_triangulate_stats st;
    geo_status s = geo_polygon2d_triangulate(&p, &o, &t, &st);
    if (s == GEO_ERR_UNSUPPORTED) {
        /* CDT without CGAL, or fan/vector with holes */
        free(xy), free(off);
        return;
    }
    assert_geo_ok(s);
    if (!c->warning) {
        assert_int_equal(st.warning_count, 0);
    } else {
        if (st.warning_count == 0 || !strstr(st.warnings[0], c->warning))
            fail_msg("%s (%s): warning \"%s\" expected, got %u: \"%s\"", c->name, geo_triangulate_method_name(method),
                     c->warning, st.warning_count, st.warning_count ? st.warnings[0] : "");
    }
    /* never outside the outline nor inside a hole; the whole domain where
     * the method can reach it exactly */
    assert_true(covered_in_domain(&p, &t));
    for (uint32_t k = 0; k < t.triangle_count; k++)
        assert_true(signed_tri_area(t.points, t.triangles + 3 * k) > 0);
    bool exact = !c->crossing;
#ifdef GEO_HAVE_CGAL
    exact = true;
#endif
    /* without CDT, ear clipping's triangles across a crossing ring are
     * kept by their centroid: inside the outline, never more than it */
    double bound = exact ? c->area : fmax(c->area, fabs(ring_area(&p, 0)));
    if (exact ? fabs(st.area_after - c->area) > 1e-12 : st.area_after > bound + 1e-12)
        fail_msg("%s (%s): area %.17g, the domain's %.17g", c->name, geo_triangulate_method_name(method),
                 st.area_after, c->area);
    geo_triangulation_free(&t);
    /* strict: the first problem is the error */
    o.strict = true;
    s = geo_polygon2d_triangulate(&p, &o, &t, &st);
    if (c->warning) {
        assert_int_equal(s, GEO_ERR_INVALID_DATA);
        assert_non_null(strstr(geo_last_error(), c->warning));
    } else {
        assert_geo_ok(s);
        geo_triangulation_free(&t);
    }
    free(xy);
    free(off);
}

static void test_ring_problems(void **state)
{
    (void)state;
    /* the domains, as simple polygons whose shoelace area is the answer */
    const double square[] = {0, 0, 1, 0, 1, 1, 0, 1};
    const double cut[] = {0.5, 0.25, 1, 0.25, 1, 0.75, 0.5, 0.75};
    const double two[] = {0.2, 0.2, 0.6, 0.2, 0.6, 0.4, 0.8, 0.4, 0.8, 0.8, 0.4, 0.8, 0.4, 0.6, 0.2, 0.6};
    const double lobe[] = {0, 0, 0.5, 0.5, 0, 1};
    const double hole_lobe[] = {0.2, 0.2, 0.5, 0.5, 0.2, 0.8};
    const double big_hole[] = {0.1, 0.1, 0.9, 0.1, 0.9, 0.9, 0.1, 0.9};
    const double through[] = {0.5, 0.4, 1, 0.3, 1, 0.7, 0.5, 0.6};
    double one = shoelace(square, 4);
    const ring_case cases[] = {
        {"hole-outside.json", "[[[0,0],[1,0],[1,1],[0,1]],[[2,0.25],[2.5,0.25],[2.5,0.75],[2,0.75]]]",
         "ring 1 (hole 0) lies outside the outline", false, one},
        {"hole-crossing.json", "[[[0,0],[1,0],[1,1],[0,1]],[[0.5,0.25],[1.5,0.25],[1.5,0.75],[0.5,0.75]]]",
         "ring 1 (hole 0) crosses ring 0 (the outline)", true, one - shoelace(cut, 4)},
        {"holes-crossing.json",
         "[[[0,0],[1,0],[1,1],[0,1]],[[0.2,0.2],[0.6,0.2],[0.6,0.6],[0.2,0.6]],[[0.4,0.4],[0.8,0.4],[0.8,0.8],"
         "[0.4,0.8]]]",
         "ring 2 (hole 1) crosses ring 1 (hole 0)", true, one - shoelace(two, 8)},
        {"bowtie.json", "[[[0,0],[1,1],[1,0],[0,1]]]", "ring 0 (the outline) crosses itself at edge 0", true,
         2 * shoelace(lobe, 3)},
        {"bowtie-hole.json", "[[[0,0],[1,0],[1,1],[0,1]],[[0.2,0.2],[0.8,0.8],[0.8,0.2],[0.2,0.8]]]",
         "ring 1 (hole 0) crosses itself at edge 0", true, one - 2 * shoelace(hole_lobe, 3)},
        {"nested.json",
         "[[[0,0],[1,0],[1,1],[0,1]],[[0.1,0.1],[0.9,0.1],[0.9,0.9],[0.1,0.9]],[[0.3,0.3],[0.7,0.3],[0.7,0.7],"
         "[0.3,0.7]]]",
         "ring 2 (hole 1) lies inside ring 1 (hole 0)", false, one - shoelace(big_hole, 4)},
        {"around.json", "[[[0,0],[1,0],[1,1],[0,1]],[[-1,-1],[2,-1],[2,2],[-1,2]]]",
         "ring 1 (hole 0) contains the outline", false, 0},
        {"through-corners.json", "[[[0,0],[1,0],[1,1],[0,1]],[[0.5,0.4],[1,0.3],[1.5,0.5],[1,0.7],[0.5,0.6]]]",
         "ring 1 (hole 0) crosses ring 0 (the outline) at edge 1", true, one - shoelace(through, 4)},
        /* touching is allowed: a hole with an edge on the outline's, and
         * holes sharing a corner */
        {"touching.json", "[[[0,0],[1,0],[1,1],[0,1]],[[0.5,0.4],[1,0.3],[1,0.7],[0.5,0.6]]]", NULL, false,
         one - shoelace(through, 4)},
        {"corner.json",
         "[[[0,0],[1,0],[1,1],[0,1]],[[0.2,0.2],[0.5,0.2],[0.5,0.5],[0.2,0.5]],[[0.5,0.5],[0.8,0.5],[0.8,0.8],"
         "[0.5,0.8]]]",
         NULL, false, one - 2 * 0.09},
    };
    const geo_triangulate_method methods[] = {GEO_TRIANGULATE_EAR, GEO_TRIANGULATE_CDT, GEO_TRIANGULATE_VECTOR};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        for (size_t m = 0; m < 3; m++)
            check_ring_case(&cases[i], methods[m]);
}

/* A grid of 20 x 20 square holes, valid, then with one hole moved across
 * its neighbour and one out of the outline: exactly those are told. */
static void test_ring_problems_many_holes(void **state)
{
    (void)state;
    const uint32_t g = 20, rings = 1 + g * g;
    double *xy = malloc((size_t)rings * 4 * 2 * sizeof *xy);
    uint32_t *off = malloc((rings + 1) * sizeof *off);
    assert_non_null(xy);
    assert_non_null(off);
    const double box[] = {0, 0, 0, 1, 1, 1, 1, 0}; /* clockwise, as holes may be */
    for (int k = 0; k < 4; k++)
        xy[2 * k] = box[2 * k] * (2 * g + 1), xy[2 * k + 1] = box[2 * k + 1] * (2 * g + 1);
    off[0] = 0, off[1] = 4;
    for (uint32_t h = 0; h < g * g; h++) {
        double x = 1 + 2.0 * (h % g), y = 1 + 2.0 * (h / g);
        for (int k = 0; k < 4; k++) {
            xy[2 * (4 + 4 * h + k)] = x + box[2 * k];
            xy[2 * (4 + 4 * h + k) + 1] = y + box[2 * k + 1];
        }
        off[h + 2] = 4 + 4 * (h + 1);
    }
    geo_polygon2d p = {xy, off, rings};
    geo_triangulation t;
    geo_triangulate_stats st;
    assert_geo_ok(geo_polygon2d_triangulate(&p, NULL, &t, &st));
    assert_int_equal(st.warning_count, 0);
    assert_true(st.deviation < 1e-12);
    geo_triangulation_free(&t);
    /* hole 41 (ring 42) moved by (1.5, 0.5) across hole 42; hole 399 far
     * out. (Moved by (1.5, 0) it would overlap hole 42 along collinear
     * edges only, which the checks take for touching.) */
    for (int k = 0; k < 4; k++)
        xy[2 * (4 + 4 * 41 + k)] += 1.5, xy[2 * (4 + 4 * 41 + k) + 1] += 0.5;
    for (int k = 0; k < 4; k++)
        xy[2 * (4 + 4 * 399 + k)] += 100;
    assert_geo_ok(geo_polygon2d_triangulate(&p, NULL, &t, &st));
    /* (a third, without CGAL: ear clipping's triangles across the crossing) */
    assert_true(st.warning_count >= 2);
    assert_string_equal(st.warnings[0], "ring 43 (hole 42) crosses ring 42 (hole 41) at edge 0 (edge 3 of ring 42)");
    assert_string_equal(st.warnings[1], "ring 400 (hole 399) lies outside the outline");
    assert_true(covered_in_domain(&p, &t));
    geo_triangulation_free(&t);
    free(xy);
    free(off);
}

/* The checks are near-linear: 400k-corner rings are checked and
 * triangulated in a few seconds, where trying every pair of their edges
 * (8e10 tests) would take minutes: a star with random radii in [0.05, 1]
 * (simple, but its long edges lie packed close together, which defeats a
 * grid), and a bow-tie of two half-disks (one crossing; its triangles are
 * trimmed to the domain). Ear clipping alone, with no CDT to fall back
 * on, is itself quadratic on the wide star and slow on the big bow-tie:
 * without CGAL the star's radii are in [0.999, 1] and the bow-tie has 20k
 * corners. */
/* CPU seconds to check and triangulate an n-corner star with random radii
 * in [1 - spread, 1] (into xy, room for n points). */
static double star_seconds(double *xy, uint32_t n, double spread)
{
    uint32_t seed = 99;
    for (uint32_t i = 0; i < n; i++) {
        seed = seed * 1664525u + 1013904223u;
        double r = 1 - spread * ((seed >> 8) / 16777216.0), a = 2 * M_PI * i / n;
        xy[2 * i] = r * cos(a);
        xy[2 * i + 1] = r * sin(a);
    }
    uint32_t off[2] = {0, n};
    geo_polygon2d p = {xy, off, 1};
    geo_triangulation t;
    geo_triangulate_stats st;
    double t0 = geo_cpu_seconds();
    assert_geo_ok(geo_polygon2d_triangulate(&p, NULL, &t, &st));
    double seconds = geo_cpu_seconds() - t0;
    assert_int_equal(st.warning_count, 0);
    assert_true(st.deviation < 1e-9);
    geo_triangulation_free(&t);
    return seconds;
}

static void test_ring_check_near_linear(void **state)
{
    (void)state;
    const uint32_t n = 400000;
#ifdef GEO_HAVE_CGAL
    const double spread = 0.95;
    const uint32_t bowtie_max = n;
#else
    const double spread = 0.001;
    const uint32_t bowtie_max = 20000;
#endif
    double *xy = malloc((size_t)n * 2 * sizeof *xy);
    assert_non_null(xy);
    /* 8 times the corners: near-linear takes about 9 times as long,
     * quadratic 64 times (the smaller one timed twice, for the noise) */
    double small = fmin(star_seconds(xy, n / 8, spread), star_seconds(xy, n / 8, spread));
    double big = star_seconds(xy, n, spread);
    if (big > 1 && big > 24 * small)
        fail_msg("star: %.2f s of CPU at %u corners, %.2f s at %u", big, n, small, n / 8);
    const char *sanitized = getenv("GEO_TEST_SANITIZE");
    double limit = sanitized && strcmp(sanitized, "1") == 0 ? 60.0 : 15.0;
    uint32_t off[2] = {0, n};
    geo_polygon2d p = {xy, off, 1};
    geo_triangulation t;
    geo_triangulate_stats st;
    double t0, seconds;
    /* the bow-tie, whose domain is its two lobes: checked triangle by
     * triangle against the rings at 20k corners (that check is quadratic),
     * timed and its area checked at 400k */
    for (uint32_t nb = 20000; nb <= bowtie_max; nb *= 20) {
        for (uint32_t i = 0; i < nb; i++) {
            double a = 2 * M_PI * i / nb;
            xy[2 * i] = cos(a) + (i < nb / 2 ? -3 : 0);
            xy[2 * i + 1] = sin(a);
        }
        for (uint32_t i = 0; i < nb / 2; i++)
            xy[2 * i] = -xy[2 * i] - 3;
        off[1] = nb;
        t0 = geo_cpu_seconds();
        assert_geo_ok(geo_polygon2d_triangulate(&p, NULL, &t, &st));
        seconds = geo_cpu_seconds() - t0;
        if (seconds >= limit)
            fail_msg("%u-corner bow-tie: %.2f s of CPU, limit %.0f s", nb, seconds, limit);
        assert_true(st.warning_count >= 1);
        assert_non_null(strstr(st.warnings[0], "ring 0 (the outline) crosses itself"));
        if (nb == 20000)
            assert_true(covered_in_domain(&p, &t) || t.triangle_count == 0);
#ifdef GEO_HAVE_CGAL
        double lobes = fabs(shoelace(xy, nb / 2)) + fabs(shoelace(xy + nb, nb / 2));
        if (fabs(st.area_after - lobes) > 1e-9 * lobes)
            fail_msg("%u-corner bow-tie: area %.12g, its lobes %.12g", nb, st.area_after, lobes);
#endif
        geo_triangulation_free(&t);
    }
    free(xy);
}

/* Random x-monotone polygons (simple without being star-shaped): the vector
 * method tiles them too. */
static void test_vector_method_monotone(void **state)
{
    (void)state;
    double xy[2 * 200];
    uint32_t seed = 777;
    for (int round = 0; round < 200; round++) {
        uint32_t n = 4 + round % 90, k = 0;
        /* lower chain left to right, upper chain right to left, x spread evenly */
        uint32_t lower = n / 2;
        for (uint32_t i = 0; i < lower; i++, k++) {
            seed = seed * 1664525u + 1013904223u;
            xy[2 * k] = (double)i / (lower - 1) * 10;
            xy[2 * k + 1] = -(0.1 + (seed >> 8) / 16777216.0);
        }
        for (uint32_t i = 0; i < n - lower; i++, k++) {
            seed = seed * 1664525u + 1013904223u;
            xy[2 * k] = 10 - (i + 0.5) / (n - lower) * 10;
            xy[2 * k + 1] = 0.1 + (seed >> 8) / 16777216.0;
        }
        check_tiling(xy, n, GEO_TRIANGULATE_VECTOR);
        check_tiling(xy, n, GEO_TRIANGULATE_EAR);
    }
}

/* A strip wound as a spiral has ears only at its two tips, so each clip
 * used to cost a lap of the ring: 160k corners took 9 s of CPU. */
static void test_ear_spiral_near_linear(void **state)
{
    (void)state;
#ifndef GEO_HAVE_CGAL
    print_message("skip: without CGAL ear clipping has no CDT to fall back on past its budget\n");
    skip();
#endif
    const uint32_t k = 80000, n = 2 * k;
    double *xy = malloc((size_t)n * 2 * sizeof *xy);
    assert_non_null(xy);
    for (uint32_t i = 0; i < k; i++) {
        double t = (double)i / (k - 1) * 200 * 2 * M_PI, r = 1 + t;
        xy[2 * i] = (r + 0.5) * cos(t);
        xy[2 * i + 1] = (r + 0.5) * sin(t);
        xy[2 * (n - 1 - i)] = r * cos(t);
        xy[2 * (n - 1 - i) + 1] = r * sin(t);
    }
    uint32_t off[2] = {0, n};
    geo_polygon2d poly = {xy, off, 1};
    geo_triangulation t;
    geo_triangulate_stats st;
    double t0 = geo_cpu_seconds();
    assert_geo_ok(geo_polygon2d_triangulate(&poly, NULL, &t, &st));
    double seconds = geo_cpu_seconds() - t0;
    /* quadratic work took 4 to 9 s; the sanitizers slow the linear path a few times */
    const char *sanitized = getenv("GEO_TEST_SANITIZE");
    double limit = sanitized && strcmp(sanitized, "1") == 0 ? 15.0 : 3.0;
    if (seconds >= limit)
        fail_msg("160k-corner spiral: %.2f s of CPU, limit %.0f s", seconds, limit);
    assert_true(st.deviation < 1e-9);
    if (st.budget_fallbacks)
        assert_int_equal(st.fallback_method, GEO_TRIANGULATE_CDT);
    geo_triangulation_free(&t);
    free(xy);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_newell_plane),
        cmocka_unit_test(test_method_names),
        cmocka_unit_test(test_exact_orientation),
        cmocka_unit_test(test_intersections),
        cmocka_unit_test(test_polygon_split),
        cmocka_unit_test(test_methods_simple_polygons),
        cmocka_unit_test(test_vector_method_tiles),
        cmocka_unit_test(test_ear_spiral_near_linear),
        cmocka_unit_test(test_ring_problems),
        cmocka_unit_test(test_ring_problems_many_holes),
        cmocka_unit_test(test_ring_check_near_linear),
        cmocka_unit_test(test_vector_method_monotone),
        cmocka_unit_test(test_json_rings),
        cmocka_unit_test(test_earcut_fixtures),
        cmocka_unit_test(test_cdt_fixtures),
        cmocka_unit_test(test_mesh_triangulate),
        cmocka_unit_test(test_mesh_triangulate_planar_area),
        cmocka_unit_test(test_mesh_triangulate_nonplanar),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
