/* Every mesh file assimp ships as test data (OBJ, OFF, PLY, STL and its
 * "invalid" folder) either loads with the counts assimp reports or fails with
 * a clear error; none crashes or hangs (a per-file alarm turns a hang into a
 * failure naming the file, and the ASan build catches leaks).
 *
 * Counts are compared like with like:
 * - faces: libgeo's polygon faces against assimp's faces of >= 3 indices
 *   (neither side triangulates), OBJ `l` segments against assimp's 2-index
 *   faces, points against its 1-index faces;
 * - vertices: assimp splits vertices per mesh (one per material or object) and
 *   by every attribute it carries, and its JoinIdenticalVertices merges within
 *   a mesh only; libgeo keeps one vertex per distinct OBJ v/vt/vn triple (or
 *   per file vertex) across the whole mesh. Both sides are therefore reduced
 *   to the number of distinct vertex values (position plus the attributes
 *   both sides carry, joined by assimp's rule, see count_distinct) over the
 *   vertices that faces, lines or points use (all vertices for a point
 *   cloud), across all meshes. Both raw counts are printed too.
 * Files libgeo rejects on purpose are listed below with the reason. Where
 * assimp itself fails (or finds no mesh), libgeo must fail too: there is no
 * count it could match.
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include "geo/io.h"
#include "geo/mesh.h"
#include "testutil.h"

#ifdef GEO_TEST_HAVE_ASSIMP
#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#endif

/* Files in the format folders that libgeo rejects by design. */
static const struct {
    const char *file;    /* relative to the models folder */
    const char *message; /* the error must contain this */
    const char *reason;
} expected_failures[] = {
    {"OBJ/box_UTF16BE.obj", "UTF-16", "UTF-16 text is rejected with a message saying so (issue 2)"},
    {"OBJ/number_formats.obj", "malformed number",
     "holds numbers such as '3.1+e2'; issue 2 rejects malformed numbers (assimp reads 3.1 and drops the rest)"},
    {"OFF/invalid.off", "invalid.off",
     "3 vertices, then a face of 0 corners and one indexing vertex 20 (\"2\\r20\"); assimp returns a partial mesh"},
    {"PLY/issue623.ply", "issue623.ply",
     "its vertex element declares a vertex_indices list the rows do not have; assimp ignores it"},
    {"PLY/pond.0.ply", "pond.0.ply",
     "binary body 69 bytes shorter than its 70051 declared vertices need; assimp reads past the data it has"},
    {"invalid/malformed2.obj", "malformed2.obj:23",
     "line 23 is an `f` without vertices (assimp skips it; the file's missing material alone would only warn)"},
};

/* Files assimp is not asked about, and why: it then counts as failing. */
static const struct {
    const char *file;
    const char *reason;
} assimp_skipped[] = {
    {"invalid/OutOfMemory.off", "assimp allocates for 353535235358 vertices until std::bad_alloc, for minutes"},
};

/* A folder's files that are not meshes to load directly. */
static bool skipped_file(const char *dir, const char *name)
{
    static const char *const ext[] = {".mtl", ".jpg", ".png", ".bmp", ".tga"};
    if (name[0] == '.')
        return true;
    if (strcmp(dir, "invalid") == 0)
        return false; /* everything there must be handled gracefully */
    const char *dot = strrchr(name, '.');
    for (size_t i = 0; dot && i < sizeof ext / sizeof ext[0]; i++)
        if (strcasecmp(dot, ext[i]) == 0)
            return true;
    return false;
}

typedef struct counts {
    uint64_t faces, segments, points;
    uint64_t raw_vertices;      /* as returned */
    uint64_t distinct_vertices; /* distinct values over used vertices and shared attributes */
} counts;

enum { KEY_MAX = 12 };
typedef struct vertex_key {
    float v[KEY_MAX]; /* position, then the shared attributes */
    size_t order;     /* position in the source, for first-come merging */
} vertex_key;

static int compare_keys(const void *a, const void *b)
{
    const vertex_key *x = a, *y = b;
    int c = memcmp(x->v, y->v, 3 * sizeof(float));
    if (c)
        return c;
    return (x->order > y->order) - (x->order < y->order);
}

/* assimp's JoinIdenticalVertices merges a vertex into the first earlier unique
 * one with an identical position whose every attribute (normal, uv, colour)
 * lies within 1e-5 in Euclidean distance: files written with 6 decimals can
 * hold rows that differ by 1e-6 and are merged. Both sides are counted by that
 * rule, in float arithmetic as assimp computes it (in double, PLY/Wuson.ply
 * comes out 4 vertices apart). `groups` lists the attribute widths after the
 * 3 position floats. */
static bool attributes_close(const vertex_key *a, const vertex_key *b, const int *groups, int group_count)
{
    int at = 3;
    for (int g = 0; g < group_count; g++) {
        float d2 = 0;
        for (int i = 0; i < groups[g]; i++, at++) {
            float d = a->v[at] - b->v[at];
            d2 += d * d;
        }
        if (d2 > 1e-5f * 1e-5f)
            return false;
    }
    return true;
}

static uint64_t count_distinct(vertex_key *keys, size_t n, const int *groups, int group_count)
{
    qsort(keys, n, sizeof *keys, compare_keys);
    uint64_t distinct = 0;
    for (size_t run = 0; run < n;) {
        size_t end = run + 1;
        while (end < n && memcmp(keys[end].v, keys[run].v, 3 * sizeof(float)) == 0)
            end++;
        /* Within a run of equal positions (in source order) the unique
         * vertices are moved to the front of the run. */
        size_t uniques = run;
        for (size_t i = run; i < end; i++) {
            bool merged = false;
            for (size_t u = run; u < uniques && !merged; u++)
                merged = attributes_close(&keys[i], &keys[u], groups, group_count);
            if (!merged)
                keys[uniques++] = keys[i];
        }
        distinct += uniques - run;
        run = end;
    }
    return distinct;
}

typedef struct shared_attributes {
    bool normals, uvs, colors;
} shared_attributes;

static int attribute_groups(shared_attributes a, int *groups)
{
    int n = 0;
    if (a.normals)
        groups[n++] = 3;
    if (a.uvs)
        groups[n++] = 2;
    if (a.colors)
        groups[n++] = 4;
    return n;
}

/* Equal values compare equal bitwise: -0 becomes 0 (both parse "-0"). */
static int put(vertex_key *k, int at, const float *values, int count)
{
    for (int i = 0; i < count; i++)
        k->v[at + i] = values[i] == 0.0f ? 0.0f : values[i];
    return at + count;
}

static void libgeo_counts(const geo_mesh *m, shared_attributes attr, counts *out)
{
    memset(out, 0, sizeof *out);
    out->faces = m->face_count;
    for (uint32_t l = 0; l < m->line_count; l++)
        out->segments += m->line_offsets[l + 1] - m->line_offsets[l] - 1;
    out->points = m->point_count;
    out->raw_vertices = m->vertex_count;
    bool *used = calloc(m->vertex_count ? m->vertex_count : 1, sizeof *used);
    vertex_key *keys = calloc(m->vertex_count ? m->vertex_count : 1, sizeof *keys);
    assert_non_null(used);
    assert_non_null(keys);
    bool point_cloud = m->face_count == 0 && m->line_count == 0 && m->point_count == 0;
    for (uint32_t i = 0; i < (m->face_count ? m->face_offsets[m->face_count] : 0); i++)
        used[m->indices[i]] = true;
    for (uint32_t i = 0; i < (m->line_count ? m->line_offsets[m->line_count] : 0); i++)
        used[m->line_indices[i]] = true;
    for (uint32_t i = 0; i < m->point_count; i++)
        used[m->point_indices[i]] = true;
    size_t n = 0;
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        if (!used[v] && !point_cloud)
            continue;
        vertex_key *k = &keys[n++];
        k->order = v;
        int at = put(k, 0, m->positions + 3 * (size_t)v, 3);
        if (attr.normals)
            at = put(k, at, m->normals + 3 * (size_t)v, 3);
        if (attr.uvs)
            at = put(k, at, m->uvs + 2 * (size_t)v, 2);
        if (attr.colors)
            put(k, at, m->colors + 4 * (size_t)v, 4);
    }
    int groups[3];
    out->distinct_vertices = count_distinct(keys, n, groups, attribute_groups(attr, groups));
    free(keys);
    free(used);
}

#ifdef GEO_TEST_HAVE_ASSIMP
/* The attributes both sides carry: libgeo has the array and every assimp mesh
 * with vertices has the channel. */
static shared_attributes shared_with(const geo_mesh *m, const struct aiScene *s)
{
    shared_attributes a = {m->normals != NULL, m->uvs != NULL, m->colors != NULL};
    for (unsigned i = 0; i < s->mNumMeshes; i++) {
        const struct aiMesh *am = s->mMeshes[i];
        if (am->mNumVertices == 0)
            continue;
        a.normals = a.normals && am->mNormals;
        a.uvs = a.uvs && am->mTextureCoords[0];
        a.colors = a.colors && am->mColors[0];
    }
    return a;
}

static void assimp_counts(const struct aiScene *s, shared_attributes attr, counts *out)
{
    memset(out, 0, sizeof *out);
    size_t total = 0;
    for (unsigned i = 0; i < s->mNumMeshes; i++)
        total += s->mMeshes[i]->mNumVertices;
    vertex_key *keys = calloc(total ? total : 1, sizeof *keys);
    assert_non_null(keys);
    size_t n = 0;
    for (unsigned i = 0; i < s->mNumMeshes; i++) {
        const struct aiMesh *am = s->mMeshes[i];
        for (unsigned f = 0; f < am->mNumFaces; f++) {
            unsigned k = am->mFaces[f].mNumIndices;
            if (k >= 3)
                out->faces++;
            else if (k == 2)
                out->segments++;
            else if (k == 1)
                out->points++;
        }
        out->raw_vertices += am->mNumVertices;
        for (unsigned v = 0; v < am->mNumVertices; v++) {
            vertex_key *key = &keys[n];
            key->order = n++;
            int at = put(key, 0, &am->mVertices[v].x, 3);
            if (attr.normals)
                at = put(key, at, &am->mNormals[v].x, 3);
            if (attr.uvs)
                at = put(key, at, &am->mTextureCoords[0][v].x, 2);
            if (attr.colors)
                put(key, at, &am->mColors[0][v].r, 4);
        }
    }
    int groups[3];
    out->distinct_vertices = count_distinct(keys, n, groups, attribute_groups(attr, groups));
    free(keys);
}
#endif

typedef struct report {
    char text[16384];
    size_t used;
    int failures;
} report;

static void note(report *r, bool failure, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    char line[1024];
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    print_message("%s%s\n", failure ? "FAIL " : "     ", line);
    fflush(stdout);
    if (failure) {
        r->failures++;
        int k = snprintf(r->text + r->used, sizeof r->text - r->used, "%s\n", line);
        if (k > 0 && r->used + (size_t)k < sizeof r->text)
            r->used += (size_t)k;
    }
}

static geo_format folder_format(const char *dir)
{
    geo_format f = GEO_FORMAT_AUTO; /* "OBJ", "OFF", "PLY", "STL"; AUTO for "invalid" */
    return geo_format_from_name(dir, &f) == GEO_OK ? f : GEO_FORMAT_AUTO;
}

static void check_file(const char *root, const char *dir, const char *name, report *r)
{
    char path[2048], rel[1024];
    snprintf(path, sizeof path, "%s/%s/%s", root, dir, name);
    snprintf(rel, sizeof rel, "%s/%s", dir, name);
    const char *expected_message = NULL, *reason = NULL;
    for (size_t i = 0; i < sizeof expected_failures / sizeof expected_failures[0]; i++)
        if (strcmp(rel, expected_failures[i].file) == 0)
            expected_message = expected_failures[i].message, reason = expected_failures[i].reason;

    geo_read_options options = geo_read_options_default();
    /* Files without a mesh extension (assimp's formatDetection samples) are
     * read in their folder's format. */
    if (geo_format_from_path(name) == GEO_FORMAT_AUTO)
        options.format = folder_format(dir);
    print_message("     %s\n", rel);
    fflush(stdout);
    alarm(60);
    geo_mesh *mesh = NULL;
    geo_read_stats stats;
    geo_status status = geo_mesh_read(path, &options, &mesh, &stats);
    alarm(0);
    char message[1024];
    snprintf(message, sizeof message, "%s", status ? geo_last_error() : "");

    if (status != GEO_OK) {
        bool clear = strstr(message, name) != NULL && strlen(message) > strlen(path) + 3;
        if (!clear)
            note(r, true, "%s: error message is not clear: \"%s\" (%s)", rel, message, geo_status_name(status));
        if (expected_message && !strstr(message, expected_message))
            note(r, true, "%s: expected an error mentioning \"%s\", got \"%s\"", rel, expected_message, message);
    }
    if (status == GEO_OK && expected_message)
        note(r, true, "%s: loaded, but should be rejected (%s)", rel, reason);

#ifdef GEO_TEST_HAVE_ASSIMP
    const char *assimp_skip = NULL;
    for (size_t i = 0; i < sizeof assimp_skipped / sizeof assimp_skipped[0]; i++)
        if (strcmp(rel, assimp_skipped[i].file) == 0)
            assimp_skip = assimp_skipped[i].reason;
    const struct aiScene *scene = assimp_skip ? NULL : aiImportFile(path, aiProcess_JoinIdenticalVertices);
    bool assimp_has_mesh = scene && scene->mNumMeshes > 0;
    char assimp_error[512];
    snprintf(assimp_error, sizeof assimp_error, "%s", assimp_skip ? assimp_skip : scene ? "no mesh" : aiGetErrorString());
    if (status != GEO_OK) {
        if (expected_message)
            note(r, false, "%s: rejected as expected (%s): %s", rel, reason, message);
        else if (!assimp_has_mesh)
            note(r, false, "%s: rejected (assimp too: %s): %s", rel, assimp_error, message);
        else
            note(r, true, "%s: libgeo fails where assimp loads it: %s", rel, message);
    } else if (!assimp_has_mesh) {
        if (!expected_message)
            note(r, true, "%s: libgeo loads %u vertices, %u faces where assimp fails (%s)", rel, mesh->vertex_count,
                 mesh->face_count, assimp_error);
    } else {
        shared_attributes attr = shared_with(mesh, scene);
        counts a, g;
        assimp_counts(scene, attr, &a);
        libgeo_counts(mesh, attr, &g);
        bool point_cloud = a.faces == 0 && a.segments == 0 && a.points == 0;
        bool same = g.faces == a.faces && g.segments == a.segments &&
                    (g.points == a.points || (point_cloud && g.faces == 0 && g.segments == 0)) &&
                    g.distinct_vertices == a.distinct_vertices;
        note(r, !same,
             "%s: libgeo %llu faces, %llu segments, %llu points, %llu distinct vertices (%llu raw); "
             "assimp %llu, %llu, %llu, %llu (%llu raw in %u meshes); compared on position%s%s%s",
             rel, (unsigned long long)g.faces, (unsigned long long)g.segments, (unsigned long long)g.points,
             (unsigned long long)g.distinct_vertices, (unsigned long long)g.raw_vertices,
             (unsigned long long)a.faces, (unsigned long long)a.segments, (unsigned long long)a.points,
             (unsigned long long)a.distinct_vertices, (unsigned long long)a.raw_vertices, scene->mNumMeshes,
             attr.normals ? "+normal" : "", attr.uvs ? "+uv" : "", attr.colors ? "+color" : "");
    }
    if (scene)
        aiReleaseImport(scene);
#else
    if (status == GEO_OK) {
        counts g;
        shared_attributes none = {false, false, false};
        libgeo_counts(mesh, none, &g);
        note(r, false, "%s: %llu faces, %llu distinct positions (assimp not available to compare)", rel,
             (unsigned long long)g.faces, (unsigned long long)g.distinct_vertices);
    }
#endif
    geo_mesh_destroy(mesh);
}

static int compare_names(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

static void check_folder(const char *dir)
{
    const char *root = getenv("ASSIMP_MODELS");
    if (!root)
        root = "/usr/share/assimp/models";
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", root, dir);
    DIR *d = opendir(path);
    if (!d) {
        print_message("%s missing (Debian package assimp-testmodels): skipped\n", path);
        skip();
    }
    char *names[512];
    size_t n = 0;
    for (struct dirent *e; (e = readdir(d)) && n < 512;)
        if (!skipped_file(dir, e->d_name))
            names[n++] = strdup(e->d_name);
    closedir(d);
    qsort(names, n, sizeof names[0], compare_names);
    static report storage;
    report *r = &storage;
    memset(r, 0, sizeof *r);
    for (size_t i = 0; i < n; i++) {
        char file[2048];
        snprintf(file, sizeof file, "%s/%s", path, names[i]);
        struct stat st;
        if (stat(file, &st) == 0 && S_ISREG(st.st_mode))
            check_file(root, dir, names[i], r);
        free(names[i]);
    }
    if (r->failures)
        fail_msg("%d problem(s) in %s:\n%s", r->failures, dir, r->text);
}

static void test_obj(void **state) { (void)state; check_folder("OBJ"); }
static void test_off(void **state) { (void)state; check_folder("OFF"); }
static void test_ply(void **state) { (void)state; check_folder("PLY"); }
static void test_stl(void **state) { (void)state; check_folder("STL"); }
static void test_invalid(void **state) { (void)state; check_folder("invalid"); }

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_obj), cmocka_unit_test(test_off), cmocka_unit_test(test_ply),
        cmocka_unit_test(test_stl), cmocka_unit_test(test_invalid),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
