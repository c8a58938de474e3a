/* Compressed glTF output (geo_gltf_write_options through geo_mesh_write_gltf
 * and geo_scene_write_gltf) read back: by libgeo's own reader and, where it decodes the
 * extension, by assimp's importer (no post-processing, as
 * test_gltf_assimp.c). Inputs are real assets when present (Spot and the
 * spider from ../shared/data, 2CylinderEngine and BoxTextured from Debian's
 * assimp-testmodels) and a generated sphere otherwise; each missing one is
 * skipped with a message.
 * - KHR_mesh_quantization and EXT_meshopt_compression keep the vertex order:
 *   every position within half a grid step of the original (the grid is the
 *   mesh's largest extent in 2^bits - 1 steps), normals within a byte's
 *   step, UVs within the UV grid's step; the same triangles.
 * - KHR_draco_mesh_compression reorders and merges vertices: every decoded
 *   position within Draco's bound (extent / 2^bits) of an original vertex,
 *   and no more triangles than the original (Draco drops the ones whose
 *   corners merge).
 * - an impossible combination (Draco with quantization, bits out of range)
 *   fails with GEO_ERR_INVALID_ARGUMENT and writes no file.
 * A scene with node transforms (2CylinderEngine through geo_scene_read /
 * geo_scene_write) keeps its world-space positions within the bound
 * however the grid's child nodes compose with the scene's. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "geo/draco.h"
#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/scene.h"
#include "testutil.h"

#ifdef GEO_TEST_HAVE_ASSIMP
#include <assimp/cimport.h>
#include <assimp/scene.h>
#endif

static double max_extent(const geo_mesh *m)
{
    double e = 0;
    for (int k = 0; k < 3; k++) {
        double lo = INFINITY, hi = -INFINITY;
        for (size_t i = 0; i < m->vertex_count; i++) {
            double x = m->positions[i * 3 + k];
            lo = x < lo ? x : lo;
            hi = x > hi ? x : hi;
        }
        e = hi - lo > e ? hi - lo : e;
    }
    return e;
}

/* qsort has no user pointer: the positions being sorted (tests only) */
static const float *sort_positions;
static int cmp_x(const void *a, const void *b)
{
    float x = sort_positions[*(const uint32_t *)a * 3], y = sort_positions[*(const uint32_t *)b * 3];
    return x < y ? -1 : x > y;
}

/* The largest distance (per coordinate) from a vertex of `got` to the
 * nearest vertex of `ref`, searching a window sorted by x. */
static double nearest_bound(const geo_mesh *ref, const geo_mesh *got, double window)
{
    uint32_t *order = malloc(sizeof *order * (ref->vertex_count + 1));
    assert_non_null(order);
    for (uint32_t i = 0; i < ref->vertex_count; i++)
        order[i] = i;
    sort_positions = ref->positions;
    qsort(order, ref->vertex_count, sizeof *order, cmp_x);
    double worst = 0;
    for (size_t i = 0; i < got->vertex_count; i++) {
        const float *q = got->positions + i * 3;
        size_t lo = 0, hi = ref->vertex_count;
        while (lo < hi) { /* first with x >= q.x - window */
            size_t mid = (lo + hi) / 2;
            if (ref->positions[order[mid] * 3] < q[0] - window)
                lo = mid + 1;
            else
                hi = mid;
        }
        double best = INFINITY;
        for (size_t j = lo; j < ref->vertex_count && ref->positions[order[j] * 3] <= q[0] + window; j++) {
            const float *r = ref->positions + (size_t)order[j] * 3;
            double d = 0;
            for (int k = 0; k < 3; k++)
                d = fabs((double)r[k] - q[k]) > d ? fabs((double)r[k] - q[k]) : d;
            best = d < best ? d : best;
        }
        worst = best > worst ? best : worst;
    }
    free(order);
    return worst;
}

#ifdef GEO_TEST_HAVE_ASSIMP
/* assimp's view of a file: triangles and vertices over every instance and
 * the world-space bounding box (its node transforms applied). */
typedef struct peer_counts {
    uint64_t triangles, vertices;
    double min[3], max[3];
} peer_counts;

static void walk(const struct aiScene *s, const struct aiNode *node, struct aiMatrix4x4 parent, peer_counts *out,
                 int depth)
{
    struct aiMatrix4x4 world = parent;
    aiMultiplyMatrix4(&world, &node->mTransformation);
    for (unsigned i = 0; i < node->mNumMeshes; i++) {
        const struct aiMesh *m = s->mMeshes[node->mMeshes[i]];
        for (unsigned f = 0; f < m->mNumFaces; f++)
            out->triangles += m->mFaces[f].mNumIndices == 3;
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

static bool peer_read(const char *path, peer_counts *c)
{
    const struct aiScene *as = aiImportFile(path, 0);
    if (!as)
        return false;
    memset(c, 0, sizeof *c);
    for (int k = 0; k < 3; k++)
        c->min[k] = INFINITY, c->max[k] = -INFINITY;
    struct aiMatrix4x4 id;
    aiIdentityMatrix4(&id);
    walk(as, as->mRootNode, id, c, 0);
    aiReleaseImport(as);
    return true;
}
#endif

/* assimp reads `path` with the counts it reads the uncompressed `plain`
 * with, and a world bounding box within `bound` of it (bound < 0: counts
 * only; assimp 5's glTF importer does not dequantize KHR_mesh_quantization's
 * integer positions, it reads gltfpack's own output the same way). */
static void check_assimp(const char *path, const char *plain, double bound, bool required)
{
#ifdef GEO_TEST_HAVE_ASSIMP
    peer_counts a, b;
    assert_true(peer_read(plain, &b));
    if (!peer_read(path, &a)) {
        /* assimp reads KHR_mesh_quantization; it has no Draco or meshopt decoder */
        if (required)
            fail_msg("assimp cannot read %s: %s", path, aiGetErrorString());
        printf("  assimp does not read %s (%s): not compared\n", path, aiGetErrorString());
        return;
    }
    double worst = 0;
    for (int k = 0; k < 3; k++)
        worst = fmax(worst, fmax(fabs(a.min[k] - b.min[k]), fabs(a.max[k] - b.max[k])));
    printf("  assimp: %s: %llu vertices, %llu triangles, bounding box within %.3g of the plain file's\n", path,
           (unsigned long long)a.vertices, (unsigned long long)a.triangles, worst);
    assert_int_equal(a.triangles, b.triangles);
    assert_int_equal(a.vertices, b.vertices);
    if (bound >= 0)
        assert_true(worst <= bound);
#else
    (void)path, (void)plain, (void)bound, (void)required;
#endif
}

/* `ref` written in each mode and read back. */
static void check_modes(const char *name, const geo_mesh *ref)
{
    double extent = max_extent(ref);
    char plain[512], plain_file[64];
    snprintf(plain_file, sizeof plain_file, "compress-%s-plain.glb", name);
    test_tmp_path(plain_file, plain, sizeof plain);
    assert_geo_ok(geo_mesh_write(plain, ref, NULL));
    const struct {
        const char *tag;
        geo_gltf_compression codec;
        bool quantize;
        int bits;
    } modes[] = {{"quantize", GEO_GLTF_COMPRESS_NONE, true, 14},
                 {"quantize10", GEO_GLTF_COMPRESS_NONE, true, 10},
                 {"meshopt", GEO_GLTF_COMPRESS_MESHOPT, true, 14},
                 {"meshopt-float", GEO_GLTF_COMPRESS_MESHOPT, false, 0},
                 {"draco", GEO_GLTF_COMPRESS_DRACO, false, 11}};
    for (size_t m = 0; m < sizeof modes / sizeof *modes; m++) {
        if (modes[m].codec == GEO_GLTF_COMPRESS_DRACO && !geo_draco_available()) {
            printf("  built without Draco: %s skipped\n", modes[m].tag);
            continue;
        }
        char file[64], path[512];
        snprintf(file, sizeof file, "compress-%s-%s.glb", name, modes[m].tag);
        test_tmp_path(file, path, sizeof path);
        geo_gltf_write_options o = geo_gltf_write_options_default();
        o.compression = modes[m].codec;
        o.quantize = modes[m].quantize;
        o.position_bits = modes[m].bits;
        geo_status st = geo_mesh_write_gltf(path, ref, NULL, &o);
        if (st == GEO_ERR_UNSUPPORTED && modes[m].codec == GEO_GLTF_COMPRESS_MESHOPT) {
            printf("  built without meshoptimizer: %s skipped\n", modes[m].tag);
            continue;
        }
        assert_geo_ok(st);
        geo_mesh *got;
        assert_geo_ok(geo_mesh_read(path, NULL, &got, NULL));
        uint64_t tris = geo_mesh_triangle_count(got), ref_tris = geo_mesh_triangle_count(ref);
        double worst = 0, worst_n = 0, worst_uv = 0;
        if (modes[m].codec == GEO_GLTF_COMPRESS_DRACO) {
            double bound = extent / (double)(1u << modes[m].bits) * 1.01 + extent * 1e-6;
            worst = nearest_bound(ref, got, bound * 2);
            assert_true(tris <= ref_tris);
            assert_true(tris * 10 >= ref_tris * 9);
            assert_true(worst <= bound);
        } else {
            assert_int_equal(got->vertex_count, ref->vertex_count);
            assert_int_equal(tris, ref_tris);
            double bound = modes[m].quantize ? extent / (double)((1u << modes[m].bits) - 1) * 0.5 * 1.01 + extent * 1e-6
                                             : 0.0;
            for (size_t i = 0; i < (size_t)ref->vertex_count * 3; i++) {
                double d = fabs((double)ref->positions[i] - got->positions[i]);
                worst = d > worst ? d : worst;
            }
            assert_true(worst <= bound);
            if (ref->normals && got->normals && modes[m].quantize)
                for (size_t i = 0; i < ref->vertex_count; i++) {
                    const float *a = ref->normals + i * 3, *b = got->normals + i * 3;
                    double len = sqrt((double)a[0] * a[0] + (double)a[1] * a[1] + (double)a[2] * a[2]);
                    for (int k = 0; len > 1e-6 && k < 3; k++) {
                        double d = fabs(a[k] / len - b[k]);
                        worst_n = d > worst_n ? d : worst_n;
                    }
                }
            /* bytes: half a step of 1/127 and the reader's renormalization;
             * meshopt's octahedral filter (8-bit x and y over the
             * octahedron, then rounded to bytes again) about twice that */
            double normal_bound = modes[m].codec == GEO_GLTF_COMPRESS_MESHOPT ? 3.0 / 127 : 1.0 / 127;
            if (worst_n > normal_bound)
                fail_msg("%s %s: normal error %g over %g", name, modes[m].tag, worst_n, normal_bound);
            if (ref->uvs && got->uvs)
                for (size_t i = 0; i < (size_t)ref->vertex_count * 2; i++) {
                    double d = fabs((double)ref->uvs[i] - got->uvs[i]);
                    worst_uv = d > worst_uv ? d : worst_uv;
                }
            assert_true(worst_uv <= (modes[m].quantize ? 0.5 / 4095 + 1e-5 : 0.0));
        }
        printf("  %s %s: %u vertices, %llu triangles (of %llu); position error %.3g (%.3g of the extent), "
               "normal %.3g, uv %.3g\n",
               name, modes[m].tag, got->vertex_count, (unsigned long long)tris, (unsigned long long)ref_tris, worst,
               worst / extent, worst_n, worst_uv);
        check_assimp(path, plain, modes[m].quantize ? -1.0 : worst + extent * 1e-6,
                     modes[m].codec == GEO_GLTF_COMPRESS_NONE);
        geo_mesh_destroy(got);
    }
}

#ifndef GEO_HAVE_GLTF
#define SKIP_WITHOUT_GLTF()                                                                                           \
    do {                                                                                                              \
        printf("built without glTF (GEO_WITH_GLTF=OFF): skipped\n");                                                 \
        skip();                                                                                                       \
    } while (0)
#else
#define SKIP_WITHOUT_GLTF() ((void)0)
#endif

static void test_inputs(void **state)
{
    (void)state;
    SKIP_WITHOUT_GLTF();
    char buf[512];
    const char *models = getenv("ASSIMP_MODELS");
    const struct {
        const char *name, *path;
    } inputs[] = {
        {"spot", test_shared_data("models/spot/spot_triangulated.obj", buf, sizeof buf)},
        {"engine", "2CylinderEngine-glTF-Binary/2CylinderEngine.glb"},
        {"box", "BoxTextured-glTF-Binary/BoxTextured.glb"},
    };
    geo_mesh *sphere = test_make_sphere(24, 48);
    assert_non_null(sphere);
    check_modes("sphere", sphere);
    geo_mesh_destroy(sphere);
    for (size_t i = 0; i < sizeof inputs / sizeof *inputs; i++) {
        char path[1024];
        if (!inputs[i].path)
            continue;
        if (i == 0)
            snprintf(path, sizeof path, "%s", inputs[i].path);
        else
            snprintf(path, sizeof path, "%s/glTF2/%s", models ? models : "/usr/share/assimp/models", inputs[i].path);
        if (access(path, R_OK) != 0) {
            printf("  %s missing: skipped\n", path);
            continue;
        }
        geo_mesh *m;
        geo_status st = geo_mesh_read(path, NULL, &m, NULL);
        if (st == GEO_ERR_UNSUPPORTED) {
            printf("  %s: %s: skipped\n", path, geo_last_error());
            continue;
        }
        assert_geo_ok(st);
        check_modes(inputs[i].name, m);
        geo_mesh_destroy(m);
    }
}

/* A scene with node transforms: world positions within the grid's bound. */
static void test_scene_transforms(void **state)
{
    (void)state;
    SKIP_WITHOUT_GLTF();
    const char *models = getenv("ASSIMP_MODELS");
    char path[1024], out[512];
    snprintf(path, sizeof path, "%s/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb",
             models ? models : "/usr/share/assimp/models");
    geo_scene *scene;
    geo_status st = access(path, R_OK) ? GEO_ERR_IO : geo_scene_read(path, NULL, &scene, NULL);
    if (st) {
        printf("  %s: not readable (%s): skipped\n", path, st == GEO_ERR_IO ? "missing" : geo_last_error());
        skip();
    }
    geo_mesh *ref;
    assert_geo_ok(geo_scene_flatten(scene, GEO_SCENE_NONE, &ref));
    char plain[512];
    test_tmp_path("compress-engine-scene-plain.glb", plain, sizeof plain);
    assert_geo_ok(geo_scene_write(plain, scene, NULL));
    double extent = max_extent(ref);
    for (int codec = 0; codec < 2; codec++) {
        geo_gltf_write_options o = geo_gltf_write_options_default();
        o.quantize = true;
        o.compression = codec ? GEO_GLTF_COMPRESS_MESHOPT : GEO_GLTF_COMPRESS_NONE;
        test_tmp_path(codec ? "compress-engine-scene-meshopt.glb" : "compress-engine-scene-q.glb", out, sizeof out);
        st = geo_scene_write_gltf(out, scene, NULL, NULL, &o);
        if (st == GEO_ERR_UNSUPPORTED)
            continue;
        assert_geo_ok(st);
        geo_mesh *got;
        assert_geo_ok(geo_mesh_read(out, NULL, &got, NULL));
        assert_int_equal(got->vertex_count, ref->vertex_count);
        assert_int_equal(geo_mesh_triangle_count(got), geo_mesh_triangle_count(ref));
        double worst = 0;
        for (size_t i = 0; i < (size_t)ref->vertex_count * 3; i++) {
            double d = fabs((double)ref->positions[i] - got->positions[i]);
            worst = d > worst ? d : worst;
        }
        /* each mesh's grid is at most the world extent in 2^14 - 1 steps,
         * rotated into world space (sqrt 3 at most) */
        double bound = sqrt(3.0) * extent / 16383 * 0.5 + extent * 1e-6;
        printf("  engine scene %s: world position error %.3g (bound %.3g)\n", codec ? "meshopt" : "quantize", worst,
               bound);
        assert_true(worst <= bound);
        check_assimp(out, plain, -1.0, codec == 0);
        geo_mesh_destroy(got);
    }
    geo_mesh_destroy(ref);
    geo_scene_destroy(scene);
}

static void test_bad_options(void **state)
{
    (void)state;
    SKIP_WITHOUT_GLTF();
    geo_mesh *sphere = test_make_sphere(8, 16);
    char path[512];
    test_tmp_path("compress-bad.glb", path, sizeof path);
    unlink(path);
    geo_gltf_write_options o = geo_gltf_write_options_default();
    o.compression = GEO_GLTF_COMPRESS_DRACO;
    o.quantize = true;
    assert_int_equal(geo_mesh_write_gltf(path, sphere, NULL, &o), GEO_ERR_INVALID_ARGUMENT);
    assert_int_not_equal(access(path, F_OK), 0);
    o = geo_gltf_write_options_default();
    o.quantize = true;
    o.position_bits = 17;
    assert_int_equal(geo_mesh_write_gltf(path, sphere, NULL, &o), GEO_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(geo_last_error(), "position bits 17"));
    o.position_bits = 0;
    o.normal_bits = 1;
    assert_int_equal(geo_mesh_write_gltf(path, sphere, NULL, &o), GEO_ERR_INVALID_ARGUMENT);
    assert_int_not_equal(access(path, F_OK), 0);
    /* a non-glTF output */
    test_tmp_path("compress-bad.ply", path, sizeof path);
    o = geo_gltf_write_options_default();
    o.quantize = true;
    assert_int_equal(geo_mesh_write_gltf(path, sphere, NULL, &o), GEO_ERR_INVALID_ARGUMENT);
    assert_int_not_equal(access(path, F_OK), 0);
    geo_mesh_destroy(sphere);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_bad_options), cmocka_unit_test(test_inputs),
                                       cmocka_unit_test(test_scene_transforms)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
