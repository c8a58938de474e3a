/* Replays every input kept in tests/fuzz/regressions/ (findings of the fuzz
 * targets) through the reader its extension names (.bpt: patches, either
 * format; .pts: a `geo curve --points` list): each must fail cleanly or give
 * a result that passes the same checks as in its fuzz target; a crash or
 * sanitizer report fails the test. Findings of the algorithm targets
 * (.simplify, .uv, .csg, .triangulate, .surface) run through the very harness
 * of their target (fuzz/algo_harness.h), whose invariants abort when broken;
 * a mesh file that reads goes on through its normals and subdivision checks.
 * NAME.txt beside an input describes the finding (its stack). */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "geo/curve.h"
#include "geo/io.h"
#include "geo/patch.h"

#include "fuzz/algo_harness.h"

static void *slurp(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        fail_msg("cannot open %s", path);
    size_t capacity = 4096, n = 0;
    char *data = malloc(capacity);
    assert_non_null(data);
    size_t got;
    while ((got = fread(data + n, 1, capacity - n, f)) > 0) {
        n += got;
        if (n == capacity) {
            capacity *= 2;
            data = realloc(data, capacity);
            assert_non_null(data);
        }
    }
    fclose(f);
    *size = n;
    return data;
}

/* A mesh that reads goes on through the surface harness of fuzz_surface:
 * vertex normals with every weighting, smooth and creased (the byte is the
 * weighting, bit 4 a crease angle from the next byte), and subdivision with
 * both schemes at levels 1 and 2, limit or not (the byte's bits as
 * fz_subdivide reads them, one byte per backend). */
static void surface_algorithms(const geo_mesh *mesh)
{
    for (uint8_t c = 0; c < 8; c++) {
        uint8_t normals[2] = {c, 40};
        fz_bytes b = {normals, sizeof normals, 0};
        fz_normals(mesh, &b);
    }
    static const uint8_t levels[] = {2, 3, 4, 5, 10, 11, 12, 13};
    for (size_t i = 0; i < sizeof levels; i++) {
        uint8_t subdivide[2] = {levels[i], levels[i]};
        fz_bytes b = {subdivide, sizeof subdivide, 0};
        fz_subdivide(mesh, &b, FZ_PEERS);
    }
}

static void replay(const char *path, const char *name)
{
    size_t size;
    void *data = slurp(path, &size);
    const char *dot = strrchr(name, '.');
    geo_mesh *mesh = NULL;
    geo_status s;
    fz_target_fn algorithm = dot ? fz_target_by_name(dot + 1) : NULL;
    if (algorithm) {
        algorithm(data, size);
        print_message("  %-40s %zu bytes: invariants hold\n", name, size);
        free(data);
        return;
    }
    if (dot && strcasecmp(dot, ".bpt") == 0) {
        geo_patch_set *set = NULL;
        s = geo_patch_set_read_memory(data, size, name, NULL, &set);
        if (s == GEO_OK) {
            geo_tessellate_options t = geo_tessellate_options_default();
            t.level = 3;
            if (geo_patch_set_tessellate(set, &t, &mesh, NULL) == GEO_OK) {
                assert_geo_ok(geo_mesh_check(mesh));
                for (size_t i = 0; mesh->normals && i < (size_t)mesh->vertex_count * 3; i++)
                    assert_true(isfinite(mesh->normals[i]));
            }
        }
        geo_patch_set_destroy(set);
    } else if (dot && strcasecmp(dot, ".pts") == 0) {
        float *points = NULL;
        uint32_t count = 0;
        s = geo_points_read_memory(data, size, name, NULL, &points, &count);
        for (uint32_t i = 0; s == GEO_OK && i < count * 3; i++)
            assert_true(isfinite(points[i]));
        /* every curve type, uniform then adaptive, as fuzz_pts runs them */
        geo_flatten_options flatten = geo_flatten_options_default();
        flatten.max_depth = 6;
        static const geo_curve_type types[] = {GEO_CURVE_BEZIER,  GEO_CURVE_CATMULL_ROM, GEO_CURVE_CARDINAL,
                                               GEO_CURVE_BSPLINE, GEO_CURVE_NATURAL,     GEO_CURVE_HERMITE};
        for (size_t t = 0; s == GEO_OK && t < sizeof types / sizeof types[0]; t++) {
            geo_curve_options c = geo_curve_options_default();
            c.type = types[t];
            c.parameterization = (geo_curve_parameterization)(count % 3);
            geo_curve *curve = NULL;
            if (geo_curve_create((geo_stream){points, 0}, count, &c, NULL, &curve) != GEO_OK)
                continue;
            geo_mesh *line;
            assert_geo_ok(geo_mesh_create(NULL, &line));
            if (geo_curve_to_polyline(curve, 4, NULL, line, NULL) == GEO_OK &&
                geo_curve_to_polyline(curve, 0, &flatten, line, NULL) == GEO_OK)
                assert_geo_ok(geo_mesh_check(line));
            geo_mesh_destroy(line);
            geo_curve_destroy(curve);
        }
        geo_points_free(NULL, points, count);
    } else if (dot && strcasecmp(dot, ".mtl") == 0) {
        assert_geo_ok(geo_mesh_create(NULL, &mesh));
        s = geo_mtl_read_memory(data, size, name, mesh, NULL);
    } else {
        geo_read_options o = geo_read_options_default();
        o.format = geo_format_from_path(name);
        if (o.format == GEO_FORMAT_AUTO)
            fail_msg("%s: name it after its format (.obj, .mtl, .off, .ply, .stl, .drc, .bpt, .pts) or its "
                     "algorithm target (.simplify, .uv, .csg, .triangulate, .surface)", path);
        o.skip_materials = true;
        o.memory_limit = 256u << 20;
        s = geo_mesh_read_memory(data, size, name, &o, &mesh, NULL);
        if (s == GEO_OK) {
            assert_geo_ok(geo_mesh_check(mesh));
            surface_algorithms(mesh);
        }
    }
    print_message("  %-40s %zu bytes: %s%s%s\n", name, size, geo_status_name(s), s ? ": " : "",
                  s ? geo_last_error() : "");
    geo_mesh_destroy(mesh);
    free(data);
}

static void test_regressions(void **state)
{
    (void)state;
    const char *root = getenv("GEO_SOURCE_DIR");
    if (!root)
        skip();
    char dir[4096], path[8192];
    snprintf(dir, sizeof dir, "%s/tests/fuzz/regressions", root);
    DIR *d = opendir(dir);
    if (!d) {
        print_message("  %s: not found\n", dir);
        skip();
    }
    /* sorted, so the log reads the same on every run */
    char **names = NULL;
    size_t count = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        size_t len = strlen(e->d_name);
        if (e->d_name[0] == '.' || (len > 4 && strcmp(e->d_name + len - 4, ".txt") == 0))
            continue;
        names = realloc(names, (count + 1) * sizeof *names);
        assert_non_null(names);
        names[count] = malloc(strlen(e->d_name) + 1);
        assert_non_null(names[count]);
        strcpy(names[count++], e->d_name);
    }
    closedir(d);
    for (size_t i = 0; i < count; i++)
        for (size_t j = i + 1; j < count; j++)
            if (strcmp(names[j], names[i]) < 0) {
                char *t = names[i];
                names[i] = names[j];
                names[j] = t;
            }
    for (size_t i = 0; i < count; i++) {
        snprintf(path, sizeof path, "%s/%s", dir, names[i]);
        replay(path, names[i]);
        free(names[i]);
    }
    free(names);
    print_message("  %zu regression inputs replayed\n", count);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_regressions)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
