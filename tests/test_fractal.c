/* Fractals: Koch geometry and its box-counting dimension, trees, escape-time
 * sets against the known Mandelbrot area, dimensions of known sets. */
#include "testutil.h"

#include <math.h>
#include <string.h>

#include "geo/fractal.h"
#include "geo/raster.h"

static double polyline_length(const geo_mesh *m)
{
    double len = 0.0;
    for (uint32_t i = m->line_offsets[0]; i + 1 < m->line_offsets[1]; i++) {
        const float *a = m->positions + 3 * m->line_indices[i], *b = m->positions + 3 * m->line_indices[i + 1];
        len += hypot((double)b[0] - a[0], (double)b[1] - a[1]);
    }
    return len;
}

static void test_koch(void **state)
{
    (void)state;
    for (uint32_t d = 0; d <= 6; d++) {
        geo_mesh *m;
        assert_geo_ok(geo_fractal_koch(d, false, &m));
        assert_int_equal(m->line_count, 1);
        assert_int_equal(m->line_offsets[1], (1u << (2 * d)) + 1);
        /* Each level multiplies the length by 4/3 (n = 4 parts of scale 1/3). */
        assert_float_equal(polyline_length(m), pow(4.0 / 3.0, d), 1e-4 * pow(4.0 / 3.0, d));
        const float *last = m->positions + 3 * (m->vertex_count - 1);
        assert_float_equal(last[0], 1.0, 1e-6);
        assert_float_equal(last[1], 0.0, 1e-6);
        geo_mesh_destroy(m);
    }
    geo_mesh *m;
    assert_geo_ok(geo_fractal_koch(4, true, &m));
    assert_int_equal(m->vertex_count, 3 * 256);
    assert_int_equal(m->line_indices[0], m->line_indices[m->line_offsets[1] - 1]); /* closed */
    /* The bumps point outwards: the snowflake reaches beyond its triangle. */
    geo_bounds b;
    geo_mesh_bounds(m, &b);
    assert_true(b.min[1] < -0.2f && b.max[1] > 0.86f);
    geo_mesh_destroy(m);
    assert_int_equal(geo_fractal_koch(GEO_KOCH_MAX_DEPTH + 1, false, &m), GEO_ERR_LIMIT);
}

static void test_koch_dimension(void **state)
{
    (void)state;
    const double expected = log(4.0) / log(3.0);
    for (uint32_t d = 6; d <= 7; d++) {
        geo_mesh *m;
        geo_dimension_stats st;
        assert_geo_ok(geo_fractal_koch(d, false, &m));
        assert_geo_ok(geo_fractal_dimension_lines(m, &st));
        if (fabs(st.dimension - expected) > 0.03)
            fail_msg("koch depth %u: dimension %g, expected %g", d, st.dimension, expected);
        assert_true(st.scales >= 5);
        /* Through SVG and back: the same curve, the same dimension. */
        char path[512];
        test_tmp_path("koch.svg", path, sizeof path);
        assert_geo_ok(geo_polylines_write_svg(path, m));
        geo_mesh *back;
        assert_geo_ok(geo_polylines_read_svg(path, &back));
        assert_int_equal(back->vertex_count, m->vertex_count);
        geo_dimension_stats st2;
        assert_geo_ok(geo_fractal_dimension_lines(back, &st2));
        assert_float_equal(st2.dimension, st.dimension, 1e-3);
        geo_mesh_destroy(back);
        geo_mesh_destroy(m);
    }
    /* A straight line: 1. */
    geo_mesh *line;
    assert_geo_ok(geo_mesh_create(NULL, &line));
    uint32_t idx[4097];
    for (uint32_t i = 0; i <= 4096; i++) {
        assert_geo_ok(geo_mesh_add_vertex(line, (float)i / 4096.0f, 0.0f, 0, NULL));
        idx[i] = i;
    }
    assert_geo_ok(geo_mesh_add_line(line, idx, 4097));
    geo_dimension_stats st;
    assert_geo_ok(geo_fractal_dimension_lines(line, &st));
    assert_float_equal(st.dimension, 1.0, 0.03);
    geo_mesh_destroy(line);
}

static void test_image_dimension(void **state)
{
    (void)state;
    geo_image *im;
    assert_geo_ok(geo_image_create(NULL, 512, 512, 1, GEO_PIXEL_U8, 0, &im));
    /* Box counting on a grid of 2^k boxes: a filled image counts every box
     * (2), a full-width row one box per column (1); --invert swaps them. */
    memset(im->data, 0, 512 * 512);
    geo_dimension_stats st;
    assert_geo_ok(geo_fractal_dimension_image(im, false, &st));
    assert_float_equal(st.dimension, 2.0, 1e-9);
    memset(im->data, 255, 512 * 512);
    memset(geo_image_row(im, 300), 0, 512);
    assert_geo_ok(geo_fractal_dimension_image(im, true, &st));
    assert_float_equal(st.dimension, 2.0, 0.01);
    assert_geo_ok(geo_fractal_dimension_image(im, false, &st));
    assert_float_equal(st.dimension, 1.0, 0.05);
    memset(im->data, 255, 512 * 512);
    assert_int_equal(geo_fractal_dimension_image(im, false, &st), GEO_ERR_INVALID_DATA);
    geo_image_destroy(im);
}

static void test_tree(void **state)
{
    (void)state;
    geo_tree_options o;
    memset(&o, 0, sizeof o);
    o.depth = 4;
    o.branches = 3;
    o.seed = 5;
    geo_mesh *a, *b, *c;
    geo_tree_stats st;
    assert_geo_ok(geo_fractal_tree(&o, &a, &st));
    /* Levels 0..3 are branches (1 + 3 + 9 + 27), level 4 leaves (81). */
    assert_int_equal(st.branches, 40);
    assert_int_equal(st.leaves, 81);
    assert_int_equal(a->face_count, 40 * 6 * 2 + 81 * 2);
    assert_non_null(a->normals);
    assert_geo_ok(geo_fractal_tree(&o, &b, NULL));
    assert_int_equal(a->vertex_count, b->vertex_count);
    assert_memory_equal(a->positions, b->positions, (size_t)a->vertex_count * 12); /* same seed, same tree */
    o.seed = 6;
    assert_geo_ok(geo_fractal_tree(&o, &c, NULL));
    assert_true(memcmp(a->positions, c->positions, (size_t)a->vertex_count * 12) != 0);
    geo_bounds bb;
    geo_mesh_bounds(a, &bb);
    assert_true(bb.min[1] >= -0.06f && bb.max[1] > 1.5f); /* grows up from the ground */
    geo_mesh_destroy(a);
    geo_mesh_destroy(b);
    geo_mesh_destroy(c);
    o.no_leaves = true;
    assert_geo_ok(geo_fractal_tree(&o, &a, &st));
    assert_int_equal(st.leaves, 0);
    assert_int_equal(st.branches, 121);
    geo_mesh_destroy(a);
    o.depth = 12;
    o.branches = 8;
    assert_int_equal(geo_fractal_tree(&o, &a, &st), GEO_ERR_LIMIT);
    assert_null(a);
}

static void test_escape_sets(void **state)
{
    (void)state;
    /* The Mandelbrot set's area is 1.5066 (Förstemann's pixel counting); the
     * default view covers 3.5 x 2.625 of the plane. */
    geo_escape_options o;
    memset(&o, 0, sizeof o);
    o.width = 560;
    o.height = 420;
    o.max_iterations = 1000;
    geo_image *im;
    geo_escape_stats st;
    assert_geo_ok(geo_fractal_escape(&o, &im, &st));
    double area = st.inside_fraction * 3.5 * 2.625;
    assert_float_equal(area, 1.5066, 0.03);
    assert_int_equal(im->channels, 3);
    geo_image_destroy(im);
    /* The Julia set for c = i (Figure 95) is a dendrite: no interior. For
     * c = 0 it is the unit disc. */
    o.julia = true;
    o.c[1] = 1.0;
    assert_geo_ok(geo_fractal_escape(&o, &im, &st));
    assert_true(st.inside_fraction < 0.001);
    geo_image_destroy(im);
    o.c[1] = 0.0;
    o.scale = 3.2;
    assert_geo_ok(geo_fractal_escape(&o, &im, &st));
    assert_float_equal(st.inside_fraction * 3.2 * 2.4, 3.14159, 0.03);
    geo_image_destroy(im);
    o.scale = -1.0;
    assert_int_equal(geo_fractal_escape(&o, &im, &st), GEO_ERR_INVALID_ARGUMENT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_koch),  cmocka_unit_test(test_koch_dimension), cmocka_unit_test(test_image_dimension),
        cmocka_unit_test(test_tree),  cmocka_unit_test(test_escape_sets),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
