/* OBJ + MTL reading and writing. Meshes read from real models are checked
 * against a small independent reference parser written here with strtof and
 * strtol (resolving v/vt/vn triples itself), and written meshes are read back
 * bit for bit. */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "geo/io.h"

/* ---- helpers ------------------------------------------------------------ */

static geo_status read_text(const char *text, size_t size, const char *name, geo_mesh **mesh,
                            geo_read_stats *stats)
{
    geo_read_options o = geo_read_options_default();
    o.format = GEO_FORMAT_OBJ;
    return geo_mesh_read_memory(text, size, name, &o, mesh, stats);
}

static geo_mesh *read_ok(const char *text, geo_read_stats *stats)
{
    geo_mesh *m = NULL;
    geo_read_stats local;
    assert_geo_ok(read_text(text, strlen(text), "t.obj", &m, stats ? stats : &local));
    return m;
}

/* size 0 means strlen(text) */
static void expect_error(const char *text, size_t size, const char *message)
{
    if (size == 0)
        size = strlen(text);
    geo_mesh *m = (geo_mesh *)(uintptr_t)1;
    geo_status s = read_text(text, size, "t.obj", &m, NULL);
    if (s == GEO_OK)
        fail_msg("accepted bad input %.60s", text);
    assert_null(m);
    if (!strstr(geo_last_error(), message))
        fail_msg("error '%s' does not contain '%s' (input %.60s)", geo_last_error(), message, text);
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static char *read_whole(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *buf = malloc((size_t)n + 1);
    assert_non_null(buf);
    assert_int_equal(fread(buf, 1, (size_t)n, f), (size_t)n);
    buf[n] = '\0';
    fclose(f);
    *size = (size_t)n;
    return buf;
}

static const float *vertex_uv(const geo_mesh *m, uint32_t v) { return m->uvs + (size_t)v * 2; }
static const float *vertex_normal(const geo_mesh *m, uint32_t v) { return m->normals + (size_t)v * 3; }
static uint32_t origin(const geo_mesh *m, uint32_t v) { return m->vertex_origin ? m->vertex_origin[v] : v; }

static bool same_floats(const float *a, const float *b, size_t n) { return memcmp(a, b, n * sizeof(float)) == 0; }

/* ---- an independent reference reader for plain files ---------------------- */

typedef struct ref_obj {
    float *v, *vt, *vn;
    size_t nv, nvt, nvn;
    /* per face corner: v, vt, vn (0-based; -1 absent) */
    long (*corner)[3];
    size_t ncorner;
    size_t *face_start;
    size_t nface;
} ref_obj;

static long resolve(long i, size_t count)
{
    long r = i < 0 ? (long)count + i : i - 1;
    assert_true(r >= 0 && r < (long)count);
    return r;
}

static void ref_read(const char *path, ref_obj *r)
{
    memset(r, 0, sizeof *r);
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    size_t cap_v = 1024, cap_t = 1024, cap_n = 1024, cap_c = 4096, cap_f = 1024;
    r->v = malloc(cap_v * 12);
    r->vt = malloc(cap_t * 8);
    r->vn = malloc(cap_n * 12);
    r->corner = malloc(cap_c * sizeof *r->corner);
    r->face_start = malloc(cap_f * sizeof *r->face_start);
    char line[4096];
    while (fgets(line, sizeof line, f)) {
        char *save = NULL;
        char *kw = strtok_r(line, " \t\r\n", &save);
        if (!kw)
            continue;
        if (strcmp(kw, "v") == 0) {
            if (r->nv == cap_v)
                r->v = realloc(r->v, (cap_v *= 2) * 12);
            for (int k = 0; k < 3; k++)
                r->v[r->nv * 3 + k] = strtof(strtok_r(NULL, " \t\r\n", &save), NULL);
            r->nv++;
        } else if (strcmp(kw, "vt") == 0) {
            if (r->nvt == cap_t)
                r->vt = realloc(r->vt, (cap_t *= 2) * 8);
            for (int k = 0; k < 2; k++) {
                char *t = strtok_r(NULL, " \t\r\n", &save);
                r->vt[r->nvt * 2 + k] = t ? strtof(t, NULL) : 0.0f;
            }
            r->nvt++;
        } else if (strcmp(kw, "vn") == 0) {
            if (r->nvn == cap_n)
                r->vn = realloc(r->vn, (cap_n *= 2) * 12);
            for (int k = 0; k < 3; k++)
                r->vn[r->nvn * 3 + k] = strtof(strtok_r(NULL, " \t\r\n", &save), NULL);
            r->nvn++;
        } else if (strcmp(kw, "f") == 0) {
            if (r->nface + 1 >= cap_f)
                r->face_start = realloc(r->face_start, (cap_f *= 2) * sizeof *r->face_start);
            r->face_start[r->nface++] = r->ncorner;
            for (char *t = strtok_r(NULL, " \t\r\n", &save); t; t = strtok_r(NULL, " \t\r\n", &save)) {
                if (r->ncorner == cap_c)
                    r->corner = realloc(r->corner, (cap_c *= 2) * sizeof *r->corner);
                long *c = r->corner[r->ncorner++];
                char *e;
                c[0] = resolve(strtol(t, &e, 10), r->nv);
                c[1] = c[2] = -1;
                if (*e == '/') {
                    t = e + 1;
                    if (*t != '/') {
                        c[1] = resolve(strtol(t, &e, 10), r->nvt);
                        t = e;
                    }
                    if (*t == '/')
                        c[2] = resolve(strtol(t + 1, &e, 10), r->nvn);
                }
            }
        }
    }
    r->face_start[r->nface] = r->ncorner;
    fclose(f);
}

static void ref_free(ref_obj *r)
{
    free(r->v);
    free(r->vt);
    free(r->vn);
    free(r->corner);
    free(r->face_start);
}

static int compare_triples(const void *a, const void *b)
{
    const long *x = a, *y = b;
    for (int k = 0; k < 3; k++)
        if (x[k] != y[k])
            return x[k] < y[k] ? -1 : 1;
    return 0;
}

/* The mesh holds the reference's faces corner by corner, with the values
 * the triple names; equal triples share a vertex and different ones do not
 * (§8.2); every position is a vertex. */
static void check_against_reference(const geo_mesh *m, const ref_obj *r, const char *what)
{
    assert_int_equal(m->face_count, r->nface);
    assert_int_equal(m->face_offsets[m->face_count], r->ncorner);
    bool any_uv = false, any_normal = false;
    for (size_t i = 0; i < r->ncorner; i++) {
        any_uv |= r->corner[i][1] >= 0;
        any_normal |= r->corner[i][2] >= 0;
    }
    assert_int_equal(m->uvs != NULL, any_uv);
    assert_int_equal(m->normals != NULL, any_normal);
    static const float zero[3] = {0, 0, 0};
    for (size_t f = 0; f < r->nface; f++) {
        assert_int_equal(m->face_offsets[f], r->face_start[f]);
        for (size_t i = r->face_start[f]; i < r->face_start[f + 1]; i++) {
            uint32_t v = m->indices[i];
            const long *c = r->corner[i];
            assert_true(v < m->vertex_count);
            assert_int_equal(origin(m, v), c[0]);
            if (!same_floats(m->positions + (size_t)v * 3, r->v + c[0] * 3, 3))
                fail_msg("%s: corner %zu: position differs", what, i);
            if (any_uv && !same_floats(vertex_uv(m, v), c[1] >= 0 ? r->vt + c[1] * 2 : zero, 2))
                fail_msg("%s: corner %zu: uv differs", what, i);
            if (any_normal && !same_floats(vertex_normal(m, v), c[2] >= 0 ? r->vn + c[2] * 3 : zero, 3))
                fail_msg("%s: corner %zu: normal differs", what, i);
        }
    }
    /* triple <-> vertex is one-to-one */
    long(*pairs)[4] = malloc((r->ncorner + 1) * sizeof *pairs);
    for (size_t i = 0; i < r->ncorner; i++) {
        memcpy(pairs[i], r->corner[i], 3 * sizeof(long));
        pairs[i][3] = m->indices[i];
    }
    qsort(pairs, r->ncorner, sizeof *pairs, compare_triples);
    size_t distinct = 0;
    uint8_t *seen = calloc(m->vertex_count + 1, 1);
    uint8_t *positions_used = calloc(r->nv + 1, 1);
    size_t distinct_positions = 0;
    for (size_t i = 0; i < r->ncorner; i++) {
        bool first = i == 0 || compare_triples(pairs[i - 1], pairs[i]) != 0;
        if (first) {
            distinct++;
            if (seen[pairs[i][3]])
                fail_msg("%s: two different triples share vertex %ld", what, pairs[i][3]);
            seen[pairs[i][3]] = 1;
            if (!positions_used[pairs[i][0]]++)
                distinct_positions++;
        } else if (pairs[i][3] != pairs[i - 1][3]) {
            fail_msg("%s: one triple became two vertices", what);
        }
    }
    assert_int_equal(m->vertex_count, r->nv + distinct - distinct_positions);
    free(seen);
    free(positions_used);
    free(pairs);
}

static void check_same_mesh(const geo_mesh *a, const geo_mesh *b)
{
    assert_int_equal(a->vertex_count, b->vertex_count);
    assert_int_equal(a->face_count, b->face_count);
    size_t nv = a->vertex_count;
    assert_true(same_floats(a->positions, b->positions, nv * 3));
    assert_int_equal(a->normals != NULL, b->normals != NULL);
    assert_int_equal(a->uvs != NULL, b->uvs != NULL);
    assert_int_equal(a->colors != NULL, b->colors != NULL);
    if (a->normals)
        assert_true(same_floats(a->normals, b->normals, nv * 3));
    if (a->uvs)
        assert_true(same_floats(a->uvs, b->uvs, nv * 2));
    if (a->colors)
        for (size_t i = 0; i < nv; i++)
            assert_true(same_floats(a->colors + i * 4, b->colors + i * 4, 3));
    assert_memory_equal(a->face_offsets, b->face_offsets, ((size_t)a->face_count + 1) * 4);
    assert_memory_equal(a->indices, b->indices, (size_t)a->face_offsets[a->face_count] * 4);
    assert_int_equal(a->line_count, b->line_count);
    for (uint32_t l = 0; l <= a->line_count && a->line_count; l++)
        assert_int_equal(a->line_offsets[l], b->line_offsets[l]);
    if (a->line_count)
        assert_memory_equal(a->line_indices, b->line_indices, (size_t)a->line_offsets[a->line_count] * 4);
    assert_int_equal(a->point_count, b->point_count);
    if (a->point_count)
        assert_memory_equal(a->point_indices, b->point_indices, (size_t)a->point_count * 4);
    assert_int_equal(a->group_count, b->group_count);
    for (uint32_t g = 0; g < a->group_count; g++) {
        assert_string_equal(a->groups[g].name, b->groups[g].name);
        assert_int_equal(a->groups[g].first_face, b->groups[g].first_face);
        assert_int_equal(a->groups[g].face_count, b->groups[g].face_count);
    }
    assert_int_equal(a->material_count, b->material_count);
    for (uint32_t i = 0; i < a->material_count; i++) {
        const geo_material *x = &a->materials[i], *y = &b->materials[i];
        assert_string_equal(x->name, y->name);
        assert_true(same_floats(x->ambient, y->ambient, 3) && same_floats(x->diffuse, y->diffuse, 3) &&
                    same_floats(x->specular, y->specular, 3) && same_floats(x->emissive, y->emissive, 3));
        assert_true(x->shininess == y->shininess && x->opacity == y->opacity && x->ior == y->ior);
        assert_int_equal(x->illum, y->illum);
        assert_int_equal(x->map_diffuse != NULL, y->map_diffuse != NULL);
        if (x->map_diffuse)
            assert_string_equal(x->map_diffuse, y->map_diffuse);
    }
    assert_int_equal(a->face_materials != NULL, b->face_materials != NULL);
    if (a->face_materials)
        assert_memory_equal(a->face_materials, b->face_materials, (size_t)a->face_count * 4);
    assert_int_equal(a->face_smoothing != NULL, b->face_smoothing != NULL);
    if (a->face_smoothing)
        assert_memory_equal(a->face_smoothing, b->face_smoothing, (size_t)a->face_count * 4);
}

/* ---- statement forms ---------------------------------------------------- */

static void test_vertex_and_face_forms(void **state)
{
    (void)state;
    const char *text = "v 0 0 0\n"
                       "v 1 0 0 1\n"                 /* w */
                       "v 1 1 0 0.5 0.25 1\n"         /* rgb */
                       "v 0 1 0\n"
                       "vt 0 0\nvt 1 0\nvt 1 1 0.5\nvt 0.25\n"
                       "vn 0 0 1\nvn 0 0 -1\n"
                       "f 1 2 3\n"
                       "f 1/1 2/2 3/3\n"
                       "f 1//1 3//1 4//2\n"
                       "f 1/1/1 2/2/1 3/3/2 4/4/2\n"
                       "f 1/1/1 2/2/1 3/3/2\n";
    geo_read_stats st;
    geo_mesh *m = read_ok(text, &st);
    assert_int_equal(st.positions, 4);
    assert_int_equal(st.texcoords, 4);
    assert_int_equal(st.normals, 2);
    assert_int_equal(st.faces, 5);
    assert_int_equal(m->face_count, 5);
    assert_int_equal(geo_mesh_face_size(m, 3), 4);
    /* 13 distinct triples over 4 positions, all referenced: 4 + 9 extra */
    assert_int_equal(m->vertex_count, 13);
    assert_int_equal(st.welded_vertices, 13);
    assert_non_null(m->vertex_origin);
    assert_non_null(m->uvs);
    assert_non_null(m->normals);
    assert_non_null(m->colors);
    /* the last face repeats triples of the fourth */
    for (int k = 0; k < 3; k++)
        assert_int_equal(geo_mesh_face(m, 4)[k], geo_mesh_face(m, 3)[k]);
    const uint32_t *f3 = geo_mesh_face(m, 3);
    assert_true(vertex_uv(m, f3[2])[0] == 1.0f && vertex_uv(m, f3[2])[1] == 1.0f);
    assert_true(vertex_uv(m, f3[3])[0] == 0.25f && vertex_uv(m, f3[3])[1] == 0.0f);
    assert_true(vertex_normal(m, f3[3])[2] == -1.0f);
    const uint32_t *f0 = geo_mesh_face(m, 0);
    assert_true(vertex_normal(m, f0[0])[2] == 0.0f && vertex_uv(m, f0[0])[0] == 0.0f);
    /* colours: white where the file gives none */
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        const float *c = m->colors + (size_t)v * 4;
        if (origin(m, v) == 2)
            assert_true(c[0] == 0.5f && c[1] == 0.25f && c[2] == 1.0f && c[3] == 1.0f);
        else
            assert_true(c[0] == 1.0f && c[1] == 1.0f && c[2] == 1.0f && c[3] == 1.0f);
    }
    geo_mesh_destroy(m);

    /* no vt/vn: vertices are the positions, no remap */
    m = read_ok("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nf 1 2 3\n", NULL);
    assert_int_equal(m->vertex_count, 4);
    assert_null(m->vertex_origin);
    assert_null(m->uvs);
    assert_null(m->normals);
    assert_null(m->colors);
    geo_mesh_destroy(m);

    /* per-vertex attributes (vt == vn == v): 1:1 as well */
    m = read_ok("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nvn 0 0 1\nvn 0 0 1\n"
                "f 1/1/1 2/2/2 3/3/3\n", NULL);
    assert_int_equal(m->vertex_count, 3);
    assert_null(m->vertex_origin);
    assert_true(m->uvs[2] == 1.0f && m->uvs[5] == 1.0f && m->normals[8] == 1.0f);
    geo_mesh_destroy(m);

    /* the same with a late break of the pattern: earlier corners keep their vertices */
    m = read_ok("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                "f 1/1 2/2 3/3\nf 1/2 2/2 3/3\n", NULL);
    assert_int_equal(m->vertex_count, 4);
    assert_int_equal(geo_mesh_face(m, 0)[0], 0);
    assert_int_equal(geo_mesh_face(m, 1)[0], 3);
    assert_int_equal(m->vertex_origin[3], 0);
    assert_true(m->uvs[3 * 2] == 1.0f && m->uvs[0] == 0.0f);
    geo_mesh_destroy(m);
}

static void test_negative_indices(void **state)
{
    (void)state;
    const char *text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                       "f -4 -3 -2 -1\n"
                       "v 2 0 0\nv 2 1 0\n"
                       "f -5 -2 -1\n"
                       "vt 0.5 0.5\n"
                       "f -1/-1 -2/-1 -3/-1\n";
    geo_mesh *m = read_ok(text, NULL);
    const uint32_t *f0 = geo_mesh_face(m, 0), *f1 = geo_mesh_face(m, 1);
    for (int k = 0; k < 4; k++)
        assert_int_equal(origin(m, f0[k]), (uint32_t)k);
    assert_int_equal(origin(m, f1[0]), 1);
    assert_int_equal(origin(m, f1[1]), 4);
    assert_int_equal(origin(m, f1[2]), 5);
    const uint32_t *f2 = geo_mesh_face(m, 2);
    assert_int_equal(origin(m, f2[0]), 5);
    assert_int_equal(origin(m, f2[1]), 4);
    assert_int_equal(origin(m, f2[2]), 3);
    assert_true(vertex_uv(m, f2[0])[0] == 0.5f);
    geo_mesh_destroy(m);
}

static void test_polygons_lines_points(void **state)
{
    (void)state;
    const char *text = "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 2 0\nv -1 1 0\n"
                       "f 1 2 3 4 5 6\n"
                       "l 1 2 3\n"
                       "l -1 -2\n"
                       "p 4 5\np 6\n";
    geo_read_stats st;
    geo_mesh *m = read_ok(text, &st);
    assert_int_equal(m->face_count, 1);
    assert_int_equal(geo_mesh_face_size(m, 0), 6);
    assert_int_equal(m->line_count, 2);
    assert_int_equal(m->line_offsets[1], 3);
    assert_int_equal(m->line_offsets[2], 5);
    assert_int_equal(m->line_indices[3], 5);
    assert_int_equal(m->line_indices[4], 4);
    assert_int_equal(m->point_count, 3);
    assert_int_equal(m->point_indices[0], 3);
    assert_int_equal(m->point_indices[2], 5);
    assert_int_equal(st.lines_elements, 2);
    assert_int_equal(st.points, 3);
    geo_mesh_destroy(m);

    /* lines with uvs; a polygon of 200000 corners (a line longer than the read buffer) */
    size_t n = 200000;
    char *big = malloc(n * 12 + 64);
    char *p = big;
    p += sprintf(p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nl 1/1 2/1\nf");
    for (size_t i = 0; i < n; i++)
        p += sprintf(p, " %d", (int)(i % 3) + 1);
    strcpy(p, "\n");
    m = read_ok(big, NULL);
    assert_int_equal(geo_mesh_face_size(m, 0), n);
    assert_int_equal(m->line_count, 1);
    assert_non_null(m->uvs);
    geo_mesh_destroy(m);
    free(big);
}

static void test_text_variants(void **state)
{
    (void)state;
    const char *canonical = "v 1.5 -2 3e2\nv .5 +2 -.25e-1\nv 0 1 0\nf 1 2 3\n";
    geo_mesh *ref = read_ok(canonical, NULL);
    assert_true(ref->positions[0] == 1.5f && ref->positions[2] == 300.0f && ref->positions[3] == 0.5f &&
                ref->positions[4] == 2.0f && ref->positions[5] == -0.025f);
    const char *variants[] = {
        "v 1.5 -2 3e2\r\nv .5 +2 -.25e-1\r\nv 0 1 0\r\nf 1 2 3\r\n",        /* CRLF */
        "v 1.5 -2 3e2\rv .5 +2 -.25e-1\rv 0 1 0\rf 1 2 3\r",                /* CR only */
        "v 1.5 -2 3e2\nv .5 +2 -.25e-1\nv 0 1 0\nf 1 2 3",                  /* no final newline */
        "\xef\xbb\xbfv 1.5 -2 3e2\nv .5 +2 -.25e-1\nv 0 1 0\nf 1 2 3\n",    /* UTF-8 BOM */
        "\tv\t1.5\t-2  3E+2 \nv .5 +2 -.25e-1\t\n  v 0 1 0\nf\t1 2\t 3 \n", /* tabs, spaces */
        "v 1.5 \\\n -2 3e2\nv .5 +2 \\\r\n-.25e-1\nv 0 1 0\nf 1 \\\n2 3\n", /* continuation */
        "# comment\nv 1.5 -2 3e2\n\n\nv .5 +2 -.25e-1 # not a comment: rejected below\n",
        "v 1.5 -2 3e2\nv .5 +2 -.25e-1\nv 0 1 0\nvp 0.5\ncstype bezier\nf 1 2 3\n", /* unknown statements */
        "v 1.5 -2 3e2\nv 0.5 2.0 -0.025\nv 0 1 0\nf 1 2 3\n",
    };
    for (size_t i = 0; i < sizeof variants / sizeof variants[0]; i++) {
        geo_mesh *m = NULL;
        geo_read_stats st;
        geo_status s = read_text(variants[i], strlen(variants[i]), "t.obj", &m, &st);
        if (i == 6) {
            assert_int_equal(s, GEO_ERR_INVALID_DATA);
            assert_non_null(strstr(geo_last_error(), "t.obj:5:"));
            continue;
        }
        if (s)
            fail_msg("variant %zu: %s", i, geo_last_error());
        check_same_mesh(ref, m);
        if (i == 7) {
            assert_int_equal(st.warning_count, 1);
            assert_non_null(strstr(st.warnings[0], "t.obj:4: skipped 2 unknown statement(s), the first 'vp'"));
        } else {
            assert_int_equal(st.warning_count, 0);
        }
        geo_mesh_destroy(m);
    }
    /* line numbers count CRLF, CR-only and continuation lines once each */
    expect_error("v 0 0 0\r\nv 0 0 0\r\n\r\nf 1 2 3\r\n", 0, "t.obj:4: vertex index 3 out of range (2 vertices)");
    expect_error("v 0 0 0\rv 0 0 0\r\rf 1 2 3\r", 0, "t.obj:4: vertex index 3 out of range");
    expect_error("v 0 0 \\\n0\nv 0 0 0\nf 1 2 \\\n 3\n", 0, "t.obj:5: vertex index 3 out of range");
    expect_error("\xef\xbb\xbfv 0 0 0\nf 1 1 x\n", 0, "t.obj:2: malformed vertex index 'x'");
    geo_mesh_destroy(ref);
}

static void test_malformed_input(void **state)
{
    (void)state;
    const char *tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    static const struct {
        const char *body;
        const char *message;
    } cases[] = {
        {"f 1 2 0\n", "t.obj:4: vertex index 0 is invalid (OBJ indices start at 1)"},
        {"f 1 2 4\n", "t.obj:4: vertex index 4 out of range (3 vertices)"},
        {"f 1 2 -4\n", "t.obj:4: vertex index -4 out of range (3 vertices)"},
        {"f 1 2 -0\n", "t.obj:4: vertex index 0 is invalid"},
        {"f 1 2 99999999999999999999999\n", "t.obj:4: vertex index 99999999999999999999999 out of range"},
        {"f 1 2 4294967297\n", "t.obj:4: vertex index 4294967297 out of range"},
        {"vt 0 0\nf 1/1 2/2 3/1\n", "t.obj:5: texture coordinate index 2 out of range (1 texture coordinates)"},
        {"vn 0 0 1\nf 1//1 2//1 3//-2\n", "t.obj:5: normal index -2 out of range (1 normals)"},
        {"f 1/1 2 3\n", "t.obj:4: texture coordinate index 1 out of range (0 texture coordinates)"},
        {"f 1 2 3/\n", "t.obj:4: malformed texture coordinate index"},
        {"f 1 2 3x\n", "t.obj:4: malformed corner '3x'"},
        {"f 1 2 3/1/1/1\n", "t.obj:4: texture coordinate index 1 out of range"},
        {"vt 0 0\nvn 0 0 1\nf 1 2 3/1/1/1\n", "t.obj:6: malformed corner '3/1/1/1'"},
        {"f 1 2\n", "t.obj:4: a face needs at least 3 vertices, got 2"},
        {"f\n", "t.obj:4: a face needs at least 3 vertices, got 0"},
        {"l 1\n", "t.obj:4: a line needs at least 2 vertices"},
        {"p\n", "t.obj:4: a point statement needs at least 1 vertex"},
        {"v 1 2 x\n", "t.obj:4: malformed number 'x'"},
        {"v 1 2 3.5.6\n", "t.obj:4: malformed number '3.5.6'"},
        {"v 1 2 --3\n", "t.obj:4: malformed number '--3'"},
        {"v 1 2 1e\n", "t.obj:4: malformed number '1e'"},
        {"v nan 0 0\n", "t.obj:4: non-finite number 'nan'"},
        {"v 0 -inf 0\n", "t.obj:4: non-finite number '-inf'"},
        {"v 0 0 1e39\n", "t.obj:4: number out of float range '1e39'"},
        {"vn 0 0 -4e38\n", "t.obj:4: number out of float range '-4e38'"},
        {"v 1 2\n", "t.obj:4: v needs x y z, x y z w or x y z r g b; got 2 numbers"},
        {"v 1 2 3 4 5\n", "t.obj:4: v needs x y z"},
        {"v 1 2 3 4 5 6 7 8\n", "t.obj:4: too many numbers (at most 7)"},
        {"vn 1 2\n", "t.obj:4: vn needs 3 numbers, got 2"},
        {"vt\n", "t.obj:4: vt needs u [v [w]]"},
        {"vt 1 2 3 4\n", "t.obj:4: too many numbers"},
        {"s abc\n", "t.obj:4: malformed smoothing group 'abc'"},
        {"f 1 2 3 # trailing\n", "t.obj:4: malformed vertex index '#'"},
    };
    char text[256];
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        snprintf(text, sizeof text, "%s%s", tri, cases[i].body);
        expect_error(text, 0, cases[i].message);
    }
    expect_error("", 0, "t.obj: no vertices");
    expect_error("# only a comment\n", 0, "t.obj: no vertices");
    expect_error("\xff\xfev\0 \0\x31\0", 8, "t.obj:1: UTF-16 encoded file (byte order mark FF FE)");
    expect_error("\xfe\xff\0v\0 ", 6, "UTF-16 encoded file");
    expect_error("v\0 \0\x31\0", 6, "t.obj:1: NUL bytes at the start");
    expect_error("v 0 0 0\nv 1 0 0\nv 0\0 1 0\n", 24, "t.obj:3: NUL byte");

    /* the assimp test set's broken files */
    const char *dir = getenv("ASSIMP_MODELS");
    char path[512];
    snprintf(path, sizeof path, "%s/OBJ/box_UTF16BE.obj", dir ? dir : "/usr/share/assimp/models");
    if (access(path, R_OK) == 0) {
        geo_mesh *m;
        assert_int_equal(geo_mesh_read(path, NULL, &m, NULL), GEO_ERR_INVALID_DATA);
        assert_non_null(strstr(geo_last_error(), "UTF-16"));
    }
}

/* ---- groups, materials, MTL ---------------------------------------------- */

static void test_groups_materials_smoothing(void **state)
{
    (void)state;
    char dir[512], path[600], mtl[600];
    test_tmp_path("obj_mat", dir, sizeof dir);
    mkdir(dir, 0755);
    snprintf(mtl, sizeof mtl, "%s/my lib.mtl", dir);
    write_file(mtl, "# library\n"
                    "newmtl shiny red\n"
                    "Ka 0.1 0.2 0.3\nKd 1 0 0\nKs 0.5\nKe 0 0 0.25\nNs 96.078431\n"
                    "d 0.75\nNi 1.45\nillum 3\n"
                    "map_Kd -s 1 1 1 -o 0.5 -bm 0.2 textures/red paint.png\n"
                    "map_bump -bm 0.5 bump.png\n"
                    "bump other.png\n"
                    "Tf 1 1 1\nPr 0.5\n"
                    "\n"
                    "newmtl glass\n"
                    "Kd 0.9 0.9 0.9\nTr 0.8\nmap_d alpha.png\nmap_Ks spec.png\n"
                    "zzz unknown\n");
    snprintf(path, sizeof path, "%s/model.obj", dir);
    write_file(path, "mtllib my lib.mtl\n"
                     "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                     "f 1 2 3\n"
                     "o first object\n"
                     "g body\n"
                     "usemtl shiny red\n"
                     "s 1\n"
                     "f 1 2 3\nf 2 4 3\n"
                     "g arms  legs\n"
                     "usemtl glass\n"
                     "s off\n"
                     "f 1 2 4\n"
                     "usemtl undefined one\n"
                     "s 7\n"
                     "f 1 3 4\n");
    geo_mesh *m;
    geo_read_stats st;
    assert_geo_ok(geo_mesh_read(path, NULL, &m, &st));
    assert_int_equal(m->face_count, 5);
    /* the empty "first object" group is replaced by "body" */
    assert_int_equal(m->group_count, 2);
    assert_string_equal(m->groups[0].name, "body");
    assert_int_equal(m->groups[0].first_face, 1);
    assert_int_equal(m->groups[0].face_count, 2);
    assert_string_equal(m->groups[1].name, "arms  legs");
    assert_int_equal(m->groups[1].first_face, 3);
    assert_int_equal(m->groups[1].face_count, 2);
    assert_string_equal(m->material_library, "my lib.mtl");
    assert_int_equal(m->material_count, 3);
    const geo_material *red = &m->materials[0], *glass = &m->materials[1];
    assert_string_equal(red->name, "shiny red");
    assert_true(red->ambient[0] == 0.1f && red->ambient[1] == 0.2f && red->ambient[2] == 0.3f);
    assert_true(red->diffuse[0] == 1.0f && red->diffuse[1] == 0.0f);
    assert_true(red->specular[0] == 0.5f && red->specular[1] == 0.5f && red->specular[2] == 0.5f);
    assert_true(red->emissive[2] == 0.25f);
    assert_true(red->shininess == 96.078431f && red->opacity == 0.75f && red->ior == 1.45f);
    assert_int_equal(red->illum, 3);
    assert_string_equal(red->map_diffuse, "textures/red paint.png");
    assert_string_equal(red->map_bump, "other.png");
    assert_string_equal(glass->name, "glass");
    assert_true(fabsf(glass->opacity - 0.2f) < 1e-6f);
    assert_string_equal(glass->map_opacity, "alpha.png");
    assert_string_equal(glass->map_specular, "spec.png");
    assert_string_equal(m->materials[2].name, "undefined one");
    uint32_t expect_mat[5] = {GEO_NO_MATERIAL, 0, 0, 1, 2};
    uint32_t expect_s[5] = {0, 1, 1, 0, 7};
    assert_non_null(m->face_materials);
    assert_non_null(m->face_smoothing);
    for (int f = 0; f < 5; f++) {
        assert_int_equal(m->face_materials[f], expect_mat[f]);
        assert_int_equal(m->face_smoothing[f], expect_s[f]);
    }
    /* warnings: the unknown MTL statement and the undefined material */
    assert_int_equal(st.warning_count, 2);
    assert_non_null(strstr(st.warnings[0], "my lib.mtl:22: skipped 1 unknown statement(s), the first 'zzz'"));
    assert_non_null(strstr(st.warnings[1], "model.obj:17: material 'undefined one' is not defined"));

    /* written back: .mtl beside the .obj, everything equal */
    char out[600], out_mtl[600];
    snprintf(out, sizeof out, "%s/written.obj", dir);
    snprintf(out_mtl, sizeof out_mtl, "%s/written.mtl", dir);
    unlink(out_mtl);
    assert_geo_ok(geo_mesh_write(out, m, NULL));
    assert_int_equal(access(out_mtl, R_OK), 0);
    geo_mesh *back;
    assert_geo_ok(geo_mesh_read(out, NULL, &back, &st));
    assert_int_equal(st.warning_count, 0);
    check_same_mesh(m, back);
    assert_string_equal(back->materials[0].map_bump, "other.png");
    geo_mesh_destroy(back);

    /* without materials: no .mtl, no usemtl */
    geo_write_options wo = geo_write_options_default();
    wo.no_materials = true;
    snprintf(out, sizeof out, "%s/plain.obj", dir);
    snprintf(out_mtl, sizeof out_mtl, "%s/plain.mtl", dir);
    assert_geo_ok(geo_mesh_write(out, m, &wo));
    assert_int_not_equal(access(out_mtl, R_OK), 0);
    size_t size;
    char *text = read_whole(out, &size);
    assert_null(strstr(text, "usemtl"));
    assert_null(strstr(text, "mtllib"));
    assert_non_null(strstr(text, "g arms  legs\n"));
    free(text);

    /* skip_materials: the library is not opened, usemtl still names materials */
    geo_read_options ro = geo_read_options_default();
    ro.skip_materials = true;
    assert_geo_ok(geo_mesh_read(path, &ro, &back, &st));
    assert_true(back->materials[0].diffuse[0] == 0.8f);
    assert_string_equal(back->materials[0].name, "shiny red");
    geo_mesh_destroy(back);

    /* a missing library is a warning; the geometry is all there */
    unlink(mtl);
    assert_geo_ok(geo_mesh_read(path, NULL, &back, &st));
    assert_int_equal(back->face_count, 5);
    assert_true(st.warning_count >= 1);
    assert_non_null(strstr(st.warnings[0], "model.obj:1: material library 'my lib.mtl' not found"));
    geo_mesh_destroy(back);
    geo_mesh_destroy(m);
}

static void test_mtl_errors(void **state)
{
    (void)state;
    geo_mesh *m;
    assert_geo_ok(geo_mesh_create(NULL, &m));
    const char *bad = "newmtl a\nKd 1 2\n";
    assert_int_equal(geo_mtl_read_memory(bad, strlen(bad), "x.mtl", m, NULL), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "x.mtl:2: expected 1 or 3 colour components, got 2"));
    bad = "Kd 1 1 1\n";
    assert_int_equal(geo_mtl_read_memory(bad, strlen(bad), "x.mtl", m, NULL), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "x.mtl:1: 'Kd' before the first newmtl"));
    bad = "newmtl a\r\nNs abc\r\n";
    assert_int_equal(geo_mtl_read_memory(bad, strlen(bad), "x.mtl", m, NULL), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "x.mtl:2: malformed number 'abc'"));
    bad = "newmtl a\nillum 2.5\n";
    assert_int_equal(geo_mtl_read_memory(bad, strlen(bad), "x.mtl", m, NULL), GEO_ERR_INVALID_DATA);
    bad = "newmtl a\nillum 9999999999999999\n";
    assert_int_equal(geo_mtl_read_memory(bad, strlen(bad), "x.mtl", m, NULL), GEO_ERR_INVALID_DATA);
    assert_non_null(strstr(geo_last_error(), "x.mtl:2: illum must be an integer 0..10"));
    const char *good = "\xef\xbb\xbfnewmtl  name with  spaces \r\nKd 0.5 0.5 0.5\r\nnewmtl b\nnewmtl name with  spaces\nKs 1\n";
    assert_geo_ok(geo_mtl_read_memory(good, strlen(good), "x.mtl", m, NULL));
    /* a later definition of the same name replaces the earlier one */
    assert_int_equal(m->material_count, 2);
    assert_string_equal(m->materials[0].name, "name with  spaces");
    assert_true(m->materials[0].diffuse[0] == 0.8f && m->materials[0].specular[0] == 1.0f);
    geo_mesh_destroy(m);

    /* a broken library is a warning when reading the OBJ */
    char dir[512], path[600];
    test_tmp_path("obj_badmtl", dir, sizeof dir);
    mkdir(dir, 0755);
    snprintf(path, sizeof path, "%s/bad.mtl", dir);
    write_file(path, "newmtl a\nKd x\n");
    snprintf(path, sizeof path, "%s/bad.obj", dir);
    write_file(path, "mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
    geo_read_stats st;
    assert_geo_ok(geo_mesh_read(path, NULL, &m, &st));
    assert_int_equal(m->face_count, 1);
    assert_non_null(strstr(st.warnings[0], "bad.obj:1: material library not used: "));
    assert_non_null(strstr(st.warnings[0], "bad.mtl:2: malformed number 'x'"));
    geo_mesh_destroy(m);
}

/* ---- streaming ------------------------------------------------------------ */

/* A few MB of text whose lines straddle every read-buffer boundary, in LF,
 * CRLF and continuation forms; all read alike from a file. */
static void test_streaming_large_file(void **state)
{
    (void)state;
    const size_t n = 60000;
    size_t cap = n * 200;
    char *lf = malloc(cap), *crlf = malloc(cap * 2), *cont = malloc(cap * 2);
    char *p = lf;
    for (size_t i = 0; i < n; i++) {
        p += sprintf(p, "v %zu.%03zu -%zu.5e-3 %zu\n", i, i % 1000, i % 977, i * 7 % 1013);
        p += sprintf(p, "vt 0.%zu 0.%zu\n", i % 10007, i % 31);
    }
    for (size_t i = 0; i + 2 < n; i++)
        p += sprintf(p, "f %zu/%zu %zu/%zu -%d/-%d\n", i + 1, i + 1, i + 2, i + 3, 1, 2);
    *p = '\0';
    char *q = crlf, *r = cont;
    for (const char *s = lf; *s; s++) {
        if (*s == '\n') {
            *q++ = '\r';
            /* a continuation in every third line's middle */
        }
        *q++ = *s;
        if (*s == ' ' && s[-1] != 'v' && s[-1] != 't' && s[-1] != 'f' && ((s - lf) % 3 == 0)) {
            *r++ = ' ';
            *r++ = '\\';
            *r++ = '\n';
        }
        *r++ = *s;
    }
    *q = '\0';
    *r = '\0';
    char path[512];
    geo_mesh *meshes[3];
    const char *texts[3] = {lf, crlf, cont};
    for (int k = 0; k < 3; k++) {
        test_tmp_path(k == 0 ? "stream_lf.obj" : k == 1 ? "stream_crlf.obj" : "stream_cont.obj", path, sizeof path);
        write_file(path, texts[k]);
        geo_read_stats st;
        assert_geo_ok(geo_mesh_read(path, NULL, &meshes[k], &st));
        assert_int_equal(st.bytes, strlen(texts[k]));
        if (k < 2)
            assert_int_equal(st.lines, n * 2 + n - 2);
    }
    assert_true(strlen(lf) > 3u << 20);
    assert_int_equal(meshes[0]->face_count, n - 2);
    check_same_mesh(meshes[0], meshes[1]);
    check_same_mesh(meshes[0], meshes[2]);
    /* and from memory, as a cross-check of the file path */
    geo_mesh *mem;
    assert_geo_ok(read_text(lf, strlen(lf), "m.obj", &mem, NULL));
    check_same_mesh(meshes[0], mem);
    geo_mesh_destroy(mem);
    for (int k = 0; k < 3; k++)
        geo_mesh_destroy(meshes[k]);
    free(lf);
    free(crlf);
    free(cont);
}

/* Random files mixing corner forms, per-vertex (vt == vn == v) stretches and
 * late changes of pattern, checked against the reference reader. */
static void test_random_welding(void **state)
{
    (void)state;
    uint64_t rng = 2024;
    char path[512];
    test_tmp_path("random_weld.obj", path, sizeof path);
    /* the last two rounds are large, with most vt numbered apart from v
     * (from the start, or from half way), as many exporters write them */
    for (int round = 0; round < 26; round++) {
        FILE *f = fopen(path, "wb");
        assert_non_null(f);
        int nv = round < 24 ? 50 + round * 7 : 12000, faces = round < 24 ? 300 : 9000;
        for (int i = 0; i < nv; i++)
            fprintf(f, "v %d %d.5 -%d\nvt 0.%d 0.%d\nvn 0 %d 1\n", i, i % 7, i % 5, i, i % 13, i % 3);
        int style = round % 4;
        for (int k = 0; k < faces; k++) {
            fputc('f', f);
            rng = rng * 6364136223846793005u + 1442695040888963407u;
            int form = (int)((rng >> 40) % 4); /* v, v/vt, v//vn, v/vt/vn */
            if (style == 0)
                form = 3;
            if (style == 1)
                form = k < faces / 2 ? 0 : 3;
            for (int c = 0; c < 3 + (int)((rng >> 50) % 3); c++) {
                rng = rng * 6364136223846793005u + 1442695040888963407u;
                int v = (int)((rng >> 33) % (uint64_t)nv) + 1;
                int t = v, n = v;
                bool breaks = style >= 2 ? (rng >> 20) % 4 == 0 : (k > faces * 3 / 4 && (rng >> 20) % 8 == 0);
                if (breaks)
                    t = (int)((rng >> 10) % (uint64_t)nv) + 1;
                if (breaks && style == 3)
                    n = (int)((rng >> 4) % (uint64_t)nv) + 1;
                if (round >= 24 && (round == 24 || k > faces / 2))
                    t = nv + 1 - v; /* vt in reverse order */
                bool relative = (rng >> 62) & 1;
                if (relative) {
                    v -= nv + 1;
                    t -= nv + 1;
                    n -= nv + 1;
                }
                switch (form) {
                case 0: fprintf(f, " %d", v); break;
                case 1: fprintf(f, " %d/%d", v, t); break;
                case 2: fprintf(f, " %d//%d", v, n); break;
                default: fprintf(f, " %d/%d/%d", v, t, n); break;
                }
            }
            fputc('\n', f);
        }
        fclose(f);
        geo_mesh *m;
        assert_geo_ok(geo_mesh_read(path, NULL, &m, NULL));
        ref_obj ref;
        ref_read(path, &ref);
        char what[64];
        snprintf(what, sizeof what, "random file %d", round);
        check_against_reference(m, &ref, what);
        ref_free(&ref);
        geo_mesh_destroy(m);
    }
}

/* ---- real models ------------------------------------------------------------ */

static void check_model(const char *path)
{
    geo_mesh *m;
    geo_read_stats st;
    assert_geo_ok(geo_mesh_read(path, NULL, &m, &st));
    ref_obj ref;
    ref_read(path, &ref);
    check_against_reference(m, &ref, path);
    assert_int_equal(m->vertex_count >= ref.nv, true);
    assert_int_equal(st.positions, ref.nv);
    assert_int_equal(st.texcoords, ref.nvt);
    assert_int_equal(st.normals, ref.nvn);
    /* every position as the reference reads it */
    for (size_t i = 0; i < ref.nv; i++)
        assert_true(same_floats(m->positions + i * 3, ref.v + i * 3, 3));
    ref_free(&ref);

    /* round trip: written and read back bit for bit */
    char out[512];
    test_tmp_path("roundtrip.obj", out, sizeof out);
    assert_geo_ok(geo_mesh_write(out, m, NULL));
    geo_mesh *back;
    assert_geo_ok(geo_mesh_read(out, NULL, &back, NULL));
    check_same_mesh(m, back);
    /* and once more: the written file is a fixed point */
    char out2[512];
    test_tmp_path("roundtrip2.obj", out2, sizeof out2);
    assert_geo_ok(geo_mesh_write(out2, back, NULL));
    size_t s1, s2;
    char *t1 = read_whole(out, &s1), *t2 = read_whole(out2, &s2);
    /* from the first vertex on (the mtllib line names each file's own library) */
    const char *b1 = strstr(t1, "\nv "), *b2 = strstr(t2, "\nv ");
    assert_non_null(b1);
    assert_non_null(b2);
    assert_int_equal(strlen(b1), strlen(b2));
    assert_memory_equal(b1, b2, strlen(b1));
    free(t1);
    free(t2);
    geo_mesh_destroy(back);
    geo_mesh_destroy(m);
}

static void test_real_models(void **state)
{
    (void)state;
    char dir[512];
    if (!test_shared_data("models", dir, sizeof dir))
        skip();
    static const char *files[] = {"stanford-bunny.obj", "bunny-small.obj", "armadillo-26k.obj", "fandisk.obj",
                                  "cow.obj", "teapot-tess.obj", "teddy.obj", "suzanne.obj", "beetle.obj",
                                  "spot/spot_triangulated.obj", "spot/spot_quadrangulated.obj",
                                  "spot/spot_control_mesh.obj", "spider/spider.obj", "cornell_box/cornell_box.obj"};
    int found = 0;
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        char path[700];
        snprintf(path, sizeof path, "%s/%s", dir, files[i]);
        if (access(path, R_OK) != 0)
            continue;
        found++;
        check_model(path);
    }
    print_message("%d real models checked\n", found);
}

static void test_spider_and_cornell_box(void **state)
{
    (void)state;
    char path[512];
    geo_mesh *m;
    geo_read_stats st;
    if (test_shared_data("models/spider/spider.obj", path, sizeof path)) {
        assert_geo_ok(geo_mesh_read(path, NULL, &m, &st));
        assert_int_equal(st.warning_count, 0);
        assert_int_equal(m->group_count, 19);
        assert_int_equal(m->material_count, 5);
        const geo_material *skin = &m->materials[0];
        assert_string_equal(skin->name, "Skin");
        assert_true(skin->diffuse[0] == 0.827451f && skin->diffuse[1] == 0.792157f && skin->diffuse[2] == 0.772549f);
        assert_true(skin->ambient[0] == 0.2f);
        assert_string_equal(skin->map_diffuse, ".\\wal67ar_small.jpg");
        assert_string_equal(m->materials[4].map_diffuse, ".\\engineflare1.jpg");
        uint32_t total = 0;
        for (uint32_t g = 0; g < m->group_count; g++) {
            assert_int_equal(m->groups[g].first_face, total);
            total += m->groups[g].face_count;
        }
        assert_int_equal(total, m->face_count);
        assert_non_null(m->face_materials);
        assert_non_null(m->face_smoothing);
        for (uint32_t f = 0; f < m->face_count; f++)
            assert_true(m->face_materials[f] < 5);
        geo_mesh_destroy(m);
    }
    if (test_shared_data("models/cornell_box/cornell_box.obj", path, sizeof path)) {
        assert_geo_ok(geo_mesh_read(path, NULL, &m, &st));
        assert_int_equal(st.warning_count, 0);
        assert_int_equal(m->material_count, 5);
        assert_int_equal(m->face_count, 18);
        /* "front_wall" has its only face commented out: no group for it */
        assert_int_equal(m->group_count, 8);
        assert_string_equal(m->groups[0].name, "floor");
        assert_string_equal(m->groups[1].name, "light");
        const geo_material *light = &m->materials[m->face_materials[m->groups[1].first_face]];
        assert_string_equal(light->name, "light");
        assert_true(light->ambient[0] == 20.0f && light->diffuse[1] == 1.0f);
        const geo_material *floor = &m->materials[m->face_materials[0]];
        assert_string_equal(floor->name, "white");
        /* the floor quad, by relative indices, lies in y = 0 */
        for (int k = 0; k < 4; k++)
            assert_true(m->positions[(size_t)geo_mesh_face(m, 0)[k] * 3 + 1] == 0.0f);
        /* total area from the file's numbers: 556 x 559.2 floor etc. are far below 1e7 */
        assert_true(m->face_count == m->groups[m->group_count - 1].first_face + m->groups[m->group_count - 1].face_count);
        geo_mesh_destroy(m);
    }
    if (test_shared_data("models/beetle.obj", path, sizeof path)) {
        assert_geo_ok(geo_mesh_read(path, NULL, &m, &st));
        assert_int_equal(m->face_count, 2053);
        assert_non_null(strstr(st.warnings[0], "beetle.obj:3: material library 'VWBugMesh002.mtl' not found"));
        geo_mesh_destroy(m);
    }
}

/* ---- writer --------------------------------------------------------------- */

static void test_writer(void **state)
{
    (void)state;
    geo_mesh *m = read_ok("v 0 0 0 1 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 1e-7\n"
                          "vt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
                          "g one\nf 1/1/1 2/2/1 3/3/1\ng two\nf 2/2/1 4/1/1 3/3/1\nl 1/1/1 4/1/1\np 4/1/1\n", NULL);
    char path[512];
    test_tmp_path("writer.obj", path, sizeof path);
    assert_geo_ok(geo_mesh_write(path, m, NULL));
    size_t size;
    char *text = read_whole(path, &size);
    assert_non_null(strstr(text, "\nv 0 0 0 1 0 0\n"));
    assert_non_null(strstr(text, "\nv 1 1 1e-7 1 1 1\n"));
    assert_non_null(strstr(text, "\ng one\nf 1/1/1 2/2/2 3/3/3\ng two\n"));
    assert_null(strstr(text, "mtllib"));
    free(text);
    geo_mesh *back;
    assert_geo_ok(geo_mesh_read(path, NULL, &back, NULL));
    check_same_mesh(m, back);
    geo_mesh_destroy(back);

    geo_write_options o = geo_write_options_default();
    o.no_normals = true;
    o.no_uvs = true;
    o.no_colors = true;
    assert_geo_ok(geo_mesh_write(path, m, &o));
    text = read_whole(path, &size);
    assert_null(strstr(text, "vt "));
    assert_null(strstr(text, "vn "));
    assert_non_null(strstr(text, "\nv 0 0 0\n"));
    assert_non_null(strstr(text, "\nf 1 2 3\n"));
    free(text);

    /* non-finite attributes are refused, and nothing is left behind */
    m->normals[0] = NAN;
    char fresh[512];
    test_tmp_path("writer_nan.obj", fresh, sizeof fresh);
    unlink(fresh);
    assert_int_equal(geo_mesh_write(fresh, m, NULL), GEO_ERR_INVALID_DATA);
    assert_int_not_equal(access(fresh, F_OK), 0);
    /* an unwritable place fails cleanly */
    assert_int_equal(geo_mesh_write("/nonexistent-dir/x.obj", m, &o), GEO_ERR_IO);
    geo_mesh_destroy(m);

    /* bit-exact floats across magnitudes */
    geo_mesh *g;
    assert_geo_ok(geo_mesh_create(NULL, &g));
    uint64_t state_rng = 99;
    for (int i = 0; i < 30000; i++) {
        float v[3];
        for (int k = 0; k < 3; k++) {
            uint32_t bits;
            do {
                state_rng = state_rng * 6364136223846793005u + 1442695040888963407u;
                bits = (uint32_t)(state_rng >> 32);
                memcpy(&v[k], &bits, 4);
            } while (!isfinite(v[k]));
        }
        assert_geo_ok(geo_mesh_add_vertex(g, v[0], v[1], v[2], NULL));
    }
    uint32_t tri[3] = {0, 1, 2};
    assert_geo_ok(geo_mesh_add_face(g, tri, 3));
    assert_geo_ok(geo_mesh_write(path, g, NULL));
    assert_geo_ok(geo_mesh_read(path, NULL, &back, NULL));
    check_same_mesh(g, back);
    geo_mesh_destroy(back);
    geo_mesh_destroy(g);
}

/* Format names: case-insensitive as extensions are, both ways; an unknown
 * name is refused with the list of valid ones and leaves *out alone. */
static void test_format_names(void **state)
{
    (void)state;
    for (int f = GEO_FORMAT_OBJ; f <= GEO_FORMAT_GLB; f++) {
        geo_format back = GEO_FORMAT_AUTO;
        assert_int_equal(geo_format_from_name(geo_format_name((geo_format)f), &back), GEO_OK);
        assert_int_equal(back, f);
    }
    geo_format f = GEO_FORMAT_AUTO;
    assert_int_equal(geo_format_from_name("PLY", &f), GEO_OK);
    assert_int_equal(f, GEO_FORMAT_PLY);
    assert_int_equal(geo_format_from_name("fbx", &f), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(f, GEO_FORMAT_PLY);
    assert_string_equal(geo_last_error(), "unknown format 'fbx' (expected obj, off, ply, stl, drc, gltf or glb)");
    assert_string_equal(geo_format_name(GEO_FORMAT_AUTO), "auto");
    assert_int_equal(geo_format_from_path("a/b.Off"), GEO_FORMAT_OFF);
    assert_int_equal(geo_format_from_path("a.d/b"), GEO_FORMAT_AUTO);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vertex_and_face_forms),
        cmocka_unit_test(test_format_names),
        cmocka_unit_test(test_negative_indices),
        cmocka_unit_test(test_polygons_lines_points),
        cmocka_unit_test(test_text_variants),
        cmocka_unit_test(test_malformed_input),
        cmocka_unit_test(test_groups_materials_smoothing),
        cmocka_unit_test(test_mtl_errors),
        cmocka_unit_test(test_streaming_large_file),
        cmocka_unit_test(test_random_welding),
        cmocka_unit_test(test_real_models),
        cmocka_unit_test(test_spider_and_cornell_box),
        cmocka_unit_test(test_writer),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
