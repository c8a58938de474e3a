/* geo_mesh storage and building. */
#include "testutil.h"

#include <string.h>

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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_build_quad),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
