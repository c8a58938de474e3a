#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "geo/shapes.h"
#include "testutil.h"

const char *test_shared_data(const char *relative, char *buf, size_t size)
{
    const char *root = getenv("GEO_SHARED_DATA");
    if (!root) {
        print_message("skip: GEO_SHARED_DATA is not set\n");
        return NULL;
    }
    snprintf(buf, size, "%s/%s", root, relative);
    if (access(buf, R_OK) != 0) {
        print_message("skip: %s not found\n", buf);
        return NULL;
    }
    return buf;
}

const char *test_tmp_path(const char *name, char *buf, size_t size)
{
    const char *root = getenv("GEO_TEST_TMP");
    snprintf(buf, size, "%s/%s", root ? root : "/tmp", name);
    return buf;
}

geo_mesh *test_make_sphere(int stacks, int slices)
{
    geo_shape_options o = geo_shape_options_default();
    o.segments = (uint32_t)slices;
    o.rings = (uint32_t)stacks;
    geo_mesh *m;
    assert_geo_ok(geo_shape_create(GEO_SHAPE_SPHERE, &o, &m));
    geo_mesh_drop_attributes(m, GEO_ATTR_NORMAL | GEO_ATTR_UV);
    return m;
}
