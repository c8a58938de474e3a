/* Every glTF 2.0 file assimp ships as test data (Debian assimp-testmodels,
 * models/glTF2) either loads with the counts assimp's importer reports, or
 * is one of the invalid samples (or needs an extension libgeo refuses) and
 * fails with a clear error naming the file; none crashes or hangs (a per-file
 * alarm turns a hang into a failure naming it).
 *
 * assimp is asked with no post-processing (aiImportFile flags 0): its glTF2
 * importer already makes one aiMesh per primitive with the primitive's
 * vertices as they are (one per POSITION element) and triangles for the
 * triangle modes, strips and fans included, as libgeo's scene does.
 * JoinIdenticalVertices would merge vertices inside each aiMesh, which
 * libgeo's reader does not do, and Triangulate has no polygon to split, so
 * either would only make the counts less comparable. Compared:
 * - per file mesh: the sums over every primitive of triangles, line
 *   segments, points and vertices against the sums over assimp's meshes;
 * - per instance: geo_mesh_read's flattened default scene against assimp's
 *   node tree, triangles and vertices summed over every node's meshes, and
 *   the bounding box of the world-space positions (assimp's node transforms
 *   against libgeo's), within 1e-5 of the diagonal.
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/scene.h"
#include "testutil.h"

#ifdef GEO_TEST_HAVE_ASSIMP
#include <assimp/cimport.h>
#include <assimp/scene.h>
#endif

/* The invalid samples and the files that need what libgeo refuses: the
 * error must contain `message`. */
static const struct {
    const char *file; /* relative to models/glTF2 */
    const char *message;
    geo_status status;
} expected_failures[] = {
    {"BoxTextured-glTF-techniqueWebGL/BoxTextured.gltf", "extension KHR_technique_webgl is not supported",
     GEO_ERR_UNSUPPORTED},
    {"BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", "POSITION: element 0 is not finite", GEO_ERR_INVALID_DATA},
    {"IncorrectVertexArrays/Cube.gltf", "bufferViews[2]: bytes 504 to 936 beyond buffer 0", GEO_ERR_INVALID_DATA},
    {"IndexOutOfRange/AllIndicesOutOfRange.gltf", "meshes[0].primitives[0].indices: index 65535 out of range",
     GEO_ERR_INVALID_DATA},
    {"IndexOutOfRange/IndexOutOfRange.gltf", "meshes[0].primitives[0].indices: index 255 out of range",
     GEO_ERR_INVALID_DATA},
    {"MissingBin/BoxTextured.gltf", "BoxTextured0.bin", GEO_ERR_IO},
    {"RecursiveNodes/RecursiveNodes.gltf", "cycle", GEO_ERR_INVALID_DATA},
    {"SchemaFailures/sceneWrongType.gltf", "scene: expected an index", GEO_ERR_INVALID_DATA},
    {"TestNoRootNode/NoScene.gltf", "scene: scene 0 out of range (0 scenes)", GEO_ERR_INVALID_DATA},
    {"issue_3269/texcoord_crash.gltf", "attributes: TEXCOORD_1 without TEXCOORD_0", GEO_ERR_INVALID_DATA},
#ifndef GEO_HAVE_DRACO
    {"draco/2CylinderEngine.gltf", "extension KHR_draco_mesh_compression is not supported", GEO_ERR_UNSUPPORTED},
#endif
    {"wrongTypes/badArray.gltf", "meshes[0].primitives: expected an array", GEO_ERR_INVALID_DATA},
    {"wrongTypes/badExtension.gltf", "KHR_texture_transform: expected an object", GEO_ERR_INVALID_DATA},
    {"wrongTypes/badNumber.gltf", "normalTexture.scale: expected a number", GEO_ERR_INVALID_DATA},
    {"wrongTypes/badObject.gltf", "pbrMetallicRoughness: expected an object", GEO_ERR_INVALID_DATA},
    {"wrongTypes/badString.gltf", "scenes[0].name: expected a string", GEO_ERR_INVALID_DATA},
    {"wrongTypes/badUint.gltf", "baseColorTexture.index: texture -1 out of range", GEO_ERR_INVALID_DATA},
};

typedef struct tally {
    uint64_t triangles, segments, points, vertices;
} tally;

static void scene_tally(const geo_scene *s, tally *t)
{
    memset(t, 0, sizeof *t);
    for (uint32_t m = 0; m < s->mesh_count; m++)
        for (uint32_t p = 0; p < s->meshes[m].primitive_count; p++) {
            const geo_mesh *g = s->meshes[m].primitives[p].mesh;
            t->triangles += g->face_count;
            for (uint32_t l = 0; l < g->line_count; l++)
                t->segments += g->line_offsets[l + 1] - g->line_offsets[l] - 1;
            t->points += g->point_count;
            t->vertices += g->vertex_count;
        }
}

#ifdef GEO_TEST_HAVE_ASSIMP
static void assimp_tally(const struct aiScene *s, tally *t)
{
    memset(t, 0, sizeof *t);
    for (unsigned i = 0; i < s->mNumMeshes; i++) {
        const struct aiMesh *m = s->mMeshes[i];
        t->vertices += m->mNumVertices;
        for (unsigned f = 0; f < m->mNumFaces; f++) {
            unsigned k = m->mFaces[f].mNumIndices;
            if (k == 3)
                t->triangles++;
            else if (k == 2)
                t->segments++;
            else if (k == 1)
                t->points++;
        }
    }
}

typedef struct instanced {
    uint64_t triangles, vertices; /* of meshes with triangles */
    double min[3], max[3];
} instanced;

static void walk(const struct aiScene *s, const struct aiNode *node, struct aiMatrix4x4 parent, instanced *out,
                 int depth)
{
    struct aiMatrix4x4 world = parent;
    aiMultiplyMatrix4(&world, &node->mTransformation);
    for (unsigned i = 0; i < node->mNumMeshes; i++) {
        const struct aiMesh *m = s->mMeshes[node->mMeshes[i]];
        uint64_t tris = 0;
        for (unsigned f = 0; f < m->mNumFaces; f++)
            tris += m->mFaces[f].mNumIndices == 3;
        if (!tris)
            continue;
        out->triangles += tris;
        out->vertices += m->mNumVertices;
        for (unsigned v = 0; v < m->mNumVertices; v++) {
            struct aiVector3D p = m->mVertices[v];
            aiTransformVecByMatrix4(&p, &world);
            const double q[3] = {p.x, p.y, p.z};
            for (int k = 0; k < 3; k++) {
                out->min[k] = fmin(out->min[k], q[k]);
                out->max[k] = fmax(out->max[k], q[k]);
            }
        }
    }
    for (unsigned c = 0; c < node->mNumChildren && depth < 256; c++)
        walk(s, node->mChildren[c], world, out, depth + 1);
}
#endif

typedef struct report {
    int checked, matched, rejected, failures;
    char text[16384];
    size_t used;
} report;

static void note(report *r, bool failure, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    char line[1024];
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    print_message("%s%s\n", failure ? "FAIL " : "     ", line);
    if (failure) {
        r->failures++;
        int k = snprintf(r->text + r->used, sizeof r->text - r->used, "%s\n", line);
        if (k > 0 && r->used + (size_t)k < sizeof r->text)
            r->used += (size_t)k;
    }
}

static void check_file(const char *root, const char *rel, report *r)
{
    char path[2048];
    snprintf(path, sizeof path, "%s/%s", root, rel);
    const char *expected = NULL;
    geo_status expected_status = GEO_OK;
    for (size_t i = 0; i < sizeof expected_failures / sizeof expected_failures[0]; i++)
        if (strcmp(rel, expected_failures[i].file) == 0)
            expected = expected_failures[i].message, expected_status = expected_failures[i].status;
    r->checked++;
    alarm(60);
    geo_scene *scene = NULL;
    geo_status s = geo_scene_read(path, NULL, &scene, NULL);
    char message[1024];
    snprintf(message, sizeof message, "%s", s ? geo_last_error() : "");
    geo_mesh *flat = NULL;
    geo_status fs = geo_mesh_read(path, NULL, &flat, NULL);
    alarm(0);
    if (expected) {
        if (s == GEO_OK || fs == GEO_OK)
            note(r, true, "%s: loaded, but must fail with \"%s\"", rel, expected);
        else if (s != expected_status || !strstr(message, expected) || !strstr(message, path))
            note(r, true, "%s: expected %s naming the file and \"%s\", got %s: %s", rel,
                 geo_status_name(expected_status), expected, geo_status_name(s), message);
        else {
            r->rejected++;
            note(r, false, "%s: rejected as expected: %s", rel, message);
        }
        geo_scene_destroy(scene);
        geo_mesh_destroy(flat);
        return;
    }
    if (s != GEO_OK || fs != GEO_OK) {
        note(r, true, "%s: fails: %s", rel, s ? message : geo_last_error());
        geo_scene_destroy(scene);
        geo_mesh_destroy(flat);
        return;
    }
    tally g;
    scene_tally(scene, &g);
#ifdef GEO_TEST_HAVE_ASSIMP
    const struct aiScene *as = aiImportFile(path, 0);
    if (!as) {
        note(r, true, "%s: libgeo loads it, assimp fails: %s", rel, aiGetErrorString());
    } else {
        tally a;
        assimp_tally(as, &a);
        instanced in = {0, 0, {INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
        struct aiMatrix4x4 identity;
        aiIdentityMatrix4(&identity);
        if (as->mRootNode)
            walk(as, as->mRootNode, identity, &in, 0);
        /* the flattened mesh's vertices that faces use, per instance */
        geo_bounds b;
        geo_mesh_bounds(flat, &b);
        uint64_t flat_vertices = flat->vertex_count;
        bool same = g.triangles == a.triangles && g.segments == a.segments && g.points == a.points &&
                    g.vertices == a.vertices;
        double diag = 0;
        for (int k = 0; k < 3; k++)
            diag += (in.max[k] - in.min[k]) * (in.max[k] - in.min[k]);
        diag = sqrt(diag);
        double box = 0;
        bool any = in.triangles > 0;
        for (int k = 0; k < 3 && any; k++)
            box = fmax(box, fmax(fabs(b.min[k] - in.min[k]), fabs(b.max[k] - in.max[k])));
        /* the flattened mesh also holds the vertices of line and point
         * primitives; assimp's walk counts triangle meshes only */
        bool lines_or_points = g.segments || g.points;
        bool inst = flat->face_count == in.triangles &&
                    (lines_or_points || flat_vertices == in.vertices) && (!any || box <= 1e-5 * fmax(diag, 1e-30));
        if (same && inst)
            r->matched++;
        note(r, !(same && inst),
             "%s: libgeo %llu triangles, %llu segments, %llu points, %llu vertices; assimp %llu, %llu, %llu, %llu "
             "(%u meshes); instanced: libgeo %u triangles, %llu vertices, assimp %llu, %llu; bbox off by %.3g of %.3g",
             rel, (unsigned long long)g.triangles, (unsigned long long)g.segments, (unsigned long long)g.points,
             (unsigned long long)g.vertices, (unsigned long long)a.triangles, (unsigned long long)a.segments,
             (unsigned long long)a.points, (unsigned long long)a.vertices, as->mNumMeshes, flat->face_count,
             (unsigned long long)flat_vertices, (unsigned long long)in.triangles, (unsigned long long)in.vertices,
             box, diag);
        aiReleaseImport(as);
        /* Our writer's GLB of the flattened scene, read by assimp: the same
         * triangles (assimp repeats shared vertices per primitive, so
         * vertices are not compared). */
        char out[1024];
        test_tmp_path("gltf_assimp_out.glb", out, sizeof out);
        geo_status ws = geo_mesh_write(out, flat, NULL);
        const struct aiScene *back = ws ? NULL : aiImportFile(out, 0);
        if (ws || !back) {
            note(r, true, "%s: written as GLB: %s", rel, ws ? geo_last_error() : aiGetErrorString());
        } else {
            tally t;
            assimp_tally(back, &t);
            if (t.triangles != flat->face_count)
                note(r, true, "%s: written as GLB, assimp reads %llu triangles of %u", rel,
                     (unsigned long long)t.triangles, flat->face_count);
            aiReleaseImport(back);
        }
    }
#else
    note(r, false, "%s: %llu triangles, %llu vertices (assimp not available to compare)", rel,
         (unsigned long long)g.triangles, (unsigned long long)g.vertices);
#endif
    geo_scene_destroy(scene);
    geo_mesh_destroy(flat);
}

static int compare_names(const void *a, const void *b)
{
    return strcmp(*(const char *const *)a, *(const char *const *)b);
}

/* Every .gltf and .glb under dir (relative paths into names). */
static void collect(const char *root, const char *rel, char **names, size_t *n, size_t max)
{
    char path[2048];
    snprintf(path, sizeof path, "%s%s%s", root, rel[0] ? "/" : "", rel);
    DIR *d = opendir(path);
    if (!d)
        return;
    for (struct dirent *e; (e = readdir(d));) {
        if (e->d_name[0] == '.')
            continue;
        char child[2048], full[4096];
        snprintf(child, sizeof child, "%s%s%s", rel, rel[0] ? "/" : "", e->d_name);
        snprintf(full, sizeof full, "%s/%s", root, child);
        struct stat st;
        if (stat(full, &st) != 0)
            continue;
        if (S_ISDIR(st.st_mode)) {
            collect(root, child, names, n, max);
            continue;
        }
        const char *dot = strrchr(e->d_name, '.');
        if (dot && (strcmp(dot, ".gltf") == 0 || strcmp(dot, ".glb") == 0) && *n < max)
            names[(*n)++] = strdup(child);
    }
    closedir(d);
}

static void test_assimp_gltf2(void **state)
{
    (void)state;
    geo_scene *probe;
    if (geo_scene_read_memory("{}", 2, "probe.gltf", NULL, &probe, NULL) == GEO_ERR_UNSUPPORTED &&
        strstr(geo_last_error(), "GEO_WITH_GLTF")) {
        print_message("built without GEO_WITH_GLTF: skipped\n");
        skip();
    }
    const char *models = getenv("ASSIMP_MODELS");
    char root[1024];
    snprintf(root, sizeof root, "%s/glTF2", models ? models : "/usr/share/assimp/models");
    struct stat st;
    if (stat(root, &st) != 0) {
        print_message("%s missing (Debian package assimp-testmodels): skipped\n", root);
        skip();
    }
    char *names[1024];
    size_t n = 0;
    collect(root, "", names, &n, 1024);
    qsort(names, n, sizeof names[0], compare_names);
    static report r;
    memset(&r, 0, sizeof r);
    for (size_t i = 0; i < n; i++) {
        check_file(root, names[i], &r);
        free(names[i]);
    }
    print_message("%d files: %d match assimp's counts, %d rejected as expected, %d problems\n", r.checked, r.matched,
                  r.rejected, r.failures);
    if (r.failures)
        fail_msg("%d problem(s):\n%s", r.failures, r.text);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_assimp_gltf2)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
