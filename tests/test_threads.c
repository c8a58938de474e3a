/* Thread safety: the OBJ reader, the simplifier (geo/lod.h), the patch
 * tessellator, the threaded compare (geo/compare.h) and the threaded fBm
 * terrain (geo/terrain.h), each with its own pool of 3 workers inside each
 * job, run on two threads at once, each on its own inputs, and must
 * give bit-identical meshes to the same work done serially; each thread's
 * geo_last_error() must stay its own. Built under -DGEO_SANITIZE_THREAD=ON
 * (a CI step) ThreadSanitizer turns any data race inside those paths into a
 * failure even when the results happen to agree.
 *
 * Inputs: real models and Newell's tea set from ../shared/data when present,
 * else built-in shapes (written as OBJ text) and the built-in patch sheet. */
#define _POSIX_C_SOURCE 200809L
#include "testutil.h"

#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/compare.h"
#include "geo/io.h"
#include "geo/lod.h"
#include "geo/patch.h"
#include "geo/shapes.h"
#include "geo/terrain.h"

typedef struct job {
    /* inputs */
    char obj_path[4096];   /* read with geo_mesh_read, or ... */
    char *obj_text;        /* ... from memory when obj_path is empty */
    size_t obj_size;
    char patch_path[4096]; /* empty: the built-in patch sheet */
    double ratio;
    uint32_t level;
    char bad_name[32];     /* a malformed input this job reads; its error must name it */
    /* results */
    geo_mesh *read, *simplified, *tessellated;
    geo_compare_stats compared; /* read against simplified, on the pool */
    geo_heightfield *terrain;   /* fBm rows on the pool */
    geo_status status;
    char error[512];
    bool own_error;
} job;

static void job_fail(job *j, geo_status s, const char *what)
{
    j->status = s;
    snprintf(j->error, sizeof j->error, "%s: %s", what, geo_last_error());
}

static void job_clear(job *j)
{
    geo_mesh_destroy(j->read);
    geo_mesh_destroy(j->simplified);
    geo_mesh_destroy(j->tessellated);
    geo_heightfield_destroy(j->terrain);
    j->read = j->simplified = j->tessellated = NULL;
    j->terrain = NULL;
    j->status = GEO_OK;
    j->error[0] = '\0';
    j->own_error = false;
}

static void job_run(job *j)
{
    geo_read_options ro = geo_read_options_default();
    ro.format = GEO_FORMAT_OBJ;
    ro.skip_materials = true;
    geo_status s = j->obj_path[0] ? geo_mesh_read(j->obj_path, &ro, &j->read, NULL)
                                  : geo_mesh_read_memory(j->obj_text, j->obj_size, "shape.obj", &ro, &j->read, NULL);
    if (s) {
        job_fail(j, s, "read");
        return;
    }
    if ((s = geo_mesh_copy(j->read, &j->simplified)) != GEO_OK) {
        job_fail(j, s, "copy");
        return;
    }
    geo_lod_options lo = geo_lod_options_default();
    lo.target_ratio = j->ratio;
    if ((s = geo_lod_simplify(j->simplified, &lo, NULL)) != GEO_OK) {
        job_fail(j, s, "simplify");
        return;
    }

    geo_compare_options co = geo_compare_options_default();
    co.samples = 100000; /* more than one window of the sampler */
    co.threads = 3;
    if ((s = geo_mesh_compare(j->read, j->simplified, &co, &j->compared)) != GEO_OK) {
        job_fail(j, s, "compare");
        return;
    }

    geo_terrain_options tro = geo_terrain_options_default();
    tro.method = GEO_TERRAIN_FBM;
    tro.size = 200;
    tro.seed = (uint32_t)j->level;
    tro.threads = 3;
    if ((s = geo_terrain_generate(&tro, &j->terrain, NULL)) != GEO_OK) {
        job_fail(j, s, "terrain");
        return;
    }

    geo_patch_set *set;
    s = j->patch_path[0] ? geo_patch_set_read(j->patch_path, NULL, &set) : geo_patch_set_example(NULL, &set);
    if (s) {
        job_fail(j, s, "patches");
        return;
    }
    geo_tessellate_options to = geo_tessellate_options_default();
    to.level = j->level;
    to.uvs = true;
    s = geo_patch_set_tessellate(set, &to, &j->tessellated, NULL);
    geo_patch_set_destroy(set);
    if (s) {
        job_fail(j, s, "tessellate");
        return;
    }

    /* The error text is thread-local: a failure here must not be overwritten
     * by the other thread's failure under its own name. */
    static const char bad[] = "v 1 2 3\nf 1 2 9\n";
    geo_mesh *m = NULL;
    if (geo_mesh_read_memory(bad, sizeof bad - 1, j->bad_name, &ro, &m, NULL) == GEO_OK) {
        geo_mesh_destroy(m);
        j->own_error = false;
        return;
    }
    j->own_error = strstr(geo_last_error(), j->bad_name) != NULL;
}

static void *job_thread(void *arg)
{
    job_run(arg);
    return NULL;
}

#define SAME_ARRAY(field, n)                                                                   \
    do {                                                                                       \
        if ((a->field == NULL) != (b->field == NULL) ||                                        \
            (a->field && memcmp(a->field, b->field, (size_t)(n) * sizeof *a->field) != 0)) {    \
            print_message("  %s: %s differs\n", what, #field);                                 \
            return false;                                                                      \
        }                                                                                      \
    } while (0)

/* Bit-identical geometry and connectivity. */
static bool mesh_identical(const geo_mesh *a, const geo_mesh *b, const char *what)
{
    if (a->vertex_count != b->vertex_count || a->face_count != b->face_count || a->line_count != b->line_count ||
        a->point_count != b->point_count) {
        print_message("  %s: counts differ (%u/%u vertices, %u/%u faces)\n", what, a->vertex_count, b->vertex_count,
                      a->face_count, b->face_count);
        return false;
    }
    SAME_ARRAY(positions, 3 * (size_t)a->vertex_count);
    SAME_ARRAY(normals, 3 * (size_t)a->vertex_count);
    SAME_ARRAY(uvs, 2 * (size_t)a->vertex_count);
    SAME_ARRAY(colors, 4 * (size_t)a->vertex_count);
    SAME_ARRAY(vertex_origin, a->vertex_count);
    SAME_ARRAY(face_offsets, (size_t)a->face_count + 1);
    SAME_ARRAY(indices, a->face_offsets[a->face_count]);
    SAME_ARRAY(face_materials, a->face_count);
    SAME_ARRAY(face_smoothing, a->face_count);
    return true;
}

static char *shape_obj_text(geo_shape_kind kind, uint32_t segments, size_t *size)
{
    geo_shape_options so = geo_shape_options_default();
    so.segments = segments;
    geo_mesh *shape;
    assert_geo_ok(geo_shape_create(kind, &so, &shape));
    char path[4096];
    test_tmp_path(kind == GEO_SHAPE_TORUS ? "threads-torus.obj" : "threads-sphere.obj", path, sizeof path);
    assert_geo_ok(geo_mesh_write(path, shape, NULL));
    geo_mesh_destroy(shape);
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = malloc((size_t)n + 1);
    assert_non_null(text);
    assert_int_equal(fread(text, 1, (size_t)n, f), (size_t)n);
    fclose(f);
    remove(path);
    *size = (size_t)n;
    return text;
}

/* Real data for both jobs, or built-in inputs for both. */
static void jobs_setup(job jobs[2])
{
    memset(jobs, 0, 2 * sizeof *jobs);
    static const char *const objs[2] = {"models/bunny-small.obj", "models/cow.obj"};
    static const char *const bpts[2] = {"models/newell_teaset/teapot.bpt", "models/newell_teaset/teacup"};
    bool real = true;
    for (int i = 0; i < 2 && real; i++)
        real = test_shared_data(objs[i], jobs[i].obj_path, sizeof jobs[i].obj_path) &&
               test_shared_data(bpts[i], jobs[i].patch_path, sizeof jobs[i].patch_path);
    for (int i = 0; i < 2; i++) {
        if (!real) {
            jobs[i].obj_path[0] = jobs[i].patch_path[0] = '\0';
            jobs[i].obj_text = shape_obj_text(i ? GEO_SHAPE_TORUS : GEO_SHAPE_SPHERE, i ? 48 : 64, &jobs[i].obj_size);
        }
        jobs[i].ratio = i ? 0.3 : 0.5;
        jobs[i].level = i ? 12 : 8;
        snprintf(jobs[i].bad_name, sizeof jobs[i].bad_name, "bad-input-of-job-%d.obj", i);
    }
    print_message("  inputs: %s\n", real ? "bunny-small.obj + teapot.bpt, cow.obj + Newell teacup"
                                         : "built-in sphere and torus, built-in patch sheet");
}

static void test_concurrent_matches_serial(void **state)
{
    (void)state;
    job serial[2], parallel[2];
    jobs_setup(serial);
    for (int i = 0; i < 2; i++) {
        job_run(&serial[i]);
        if (serial[i].status)
            fail_msg("serial job %d: %s", i, serial[i].error);
        assert_true(serial[i].own_error);
        assert_geo_ok(geo_mesh_check(serial[i].simplified));
        assert_geo_ok(geo_mesh_check(serial[i].tessellated));
        /* The simplifier must have done real work, or the comparison proves little. */
        assert_true(serial[i].simplified->face_count < serial[i].read->face_count);
    }
    print_message("  job 0: %u -> %u faces, %u patch faces; job 1: %u -> %u faces, %u patch faces\n",
                  serial[0].read->face_count, serial[0].simplified->face_count, serial[0].tessellated->face_count,
                  serial[1].read->face_count, serial[1].simplified->face_count, serial[1].tessellated->face_count);

    memcpy(parallel, serial, sizeof parallel);
    for (int i = 0; i < 2; i++)
        parallel[i].read = parallel[i].simplified = parallel[i].tessellated = NULL, parallel[i].terrain = NULL;
    /* Several rounds: the threads start together, so their work overlaps. */
    for (int round = 0; round < 3; round++) {
        pthread_t threads[2];
        for (int i = 0; i < 2; i++) {
            job_clear(&parallel[i]);
            int err = pthread_create(&threads[i], NULL, job_thread, &parallel[i]);
            if (err) {
                print_message("  pthread_create: %s\n", strerror(err));
                if (i == 1)
                    pthread_join(threads[0], NULL);
                skip();
            }
        }
        for (int i = 0; i < 2; i++)
            assert_int_equal(pthread_join(threads[i], NULL), 0);
        for (int i = 0; i < 2; i++) {
            if (parallel[i].status)
                fail_msg("round %d, thread %d: %s", round, i, parallel[i].error);
            assert_true(parallel[i].own_error);
            assert_true(mesh_identical(serial[i].read, parallel[i].read, "OBJ read"));
            assert_true(mesh_identical(serial[i].simplified, parallel[i].simplified, "simplified"));
            assert_true(mesh_identical(serial[i].tessellated, parallel[i].tessellated, "tessellated"));
            const geo_compare_stats *ca = &serial[i].compared, *cb = &parallel[i].compared;
            assert_memory_equal(&ca->hausdorff, &cb->hausdorff, 9 * sizeof(double));
            assert_int_equal(ca->flips, cb->flips);
            assert_int_equal(ca->samples_a, cb->samples_a);
            assert_memory_equal(serial[i].terrain->data, parallel[i].terrain->data, 200 * 200 * sizeof(float));
        }
    }
    for (int i = 0; i < 2; i++) {
        job_clear(&parallel[i]);
        job_clear(&serial[i]);
        free(serial[i].obj_text);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_concurrent_matches_serial)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
