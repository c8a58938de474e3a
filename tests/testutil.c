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

static void *track_alloc(void *user, size_t size)
{
    test_tracking *t = user;
    size_t *p = malloc(size + 16);
    if (!p)
        return NULL;
    p[0] = size;
    t->live_bytes += (long long)size;
    t->blocks++;
    t->allocations++;
    return (char *)p + 16;
}

static void track_free(void *user, void *ptr, size_t size)
{
    test_tracking *t = user;
    if (!ptr)
        return;
    size_t *p = (size_t *)((char *)ptr - 16);
    if (p[0] != size) {
        print_message("free of %zu bytes allocated as %zu\n", size, p[0]);
        t->mismatches++;
    }
    t->live_bytes -= (long long)p[0];
    t->blocks--;
    free(p);
}

static void *track_realloc(void *user, void *ptr, size_t old_size, size_t new_size)
{
    test_tracking *t = user;
    if (!ptr)
        return track_alloc(user, new_size);
    size_t *p = (size_t *)((char *)ptr - 16);
    if (p[0] != old_size) {
        print_message("realloc from %zu bytes allocated as %zu\n", old_size, p[0]);
        t->mismatches++;
    }
    size_t was = p[0];
    size_t *q = realloc(p, new_size + 16);
    if (!q)
        return NULL;
    q[0] = new_size;
    t->live_bytes += (long long)new_size - (long long)was;
    t->allocations++;
    return (char *)q + 16;
}

geo_allocator test_tracking_allocator(test_tracking *t)
{
    *t = (test_tracking){0, 0, 0, 0};
    return (geo_allocator){track_alloc, track_realloc, track_free, t};
}
