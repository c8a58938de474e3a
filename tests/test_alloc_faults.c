/* Allocation fault injection: every entry point that takes a geo_allocator
 * (directly, through an options struct or through the object it works on)
 * must allocate only through it, free everything through it, and survive the
 * failure of any one of its allocations with GEO_ERR_OUT_OF_MEMORY, a
 * message, and nothing leaked.
 *
 * Each case is run once with a counting allocator to learn how many
 * allocations the call makes, then once for every N from 1 to that count
 * with the N-th allocation failing. malloc/calloc/realloc/free/strdup are
 * interposed at link time (-Wl,--wrap, see test_alloc_faults.cmake) so that a
 * call to the C library allocator made while a case runs is caught too.
 */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/bsp.h"
#include "geo/compare.h"
#include "geo/draco.h"
#include "geo/io.h"
#include "geo/lod.h"
#include "geo/mesh.h"
#include "geo/patch.h"
#include "geo/pn.h"
#include "geo/polygon.h"
#include "geo/shapes.h"
#include "geo/terrain.h"
#include "geo/uv.h"
#include "testutil.h"

/* ---- the C library allocator, interposed -------------------------------- */

void *__real_malloc(size_t size);
void *__real_calloc(size_t count, size_t size);
void *__real_realloc(void *ptr, size_t size);
void __real_free(void *ptr);
char *__real_strdup(const char *s);

/* Calls to the C library allocator made while a case runs. The library has
 * no globals; the test needs these because the interposers have no context. */
static bool outside_watch;
static unsigned long outside_calls;
static long outside_live; /* blocks from those calls not yet freed */
static const char *outside_first;

static void note_outside(const char *what, int blocks)
{
    if (outside_watch) {
        if (!outside_calls)
            outside_first = what;
        outside_calls++;
        outside_live += blocks;
    }
}

void *__wrap_malloc(size_t size);
void *__wrap_calloc(size_t count, size_t size);
void *__wrap_realloc(void *ptr, size_t size);
void __wrap_free(void *ptr);
char *__wrap_strdup(const char *s);

void *__wrap_malloc(size_t size)
{
    note_outside("malloc", 1);
    return __real_malloc(size);
}

void *__wrap_calloc(size_t count, size_t size)
{
    note_outside("calloc", 1);
    return __real_calloc(count, size);
}

void *__wrap_realloc(void *ptr, size_t size)
{
    note_outside("realloc", ptr ? 0 : 1);
    return __real_realloc(ptr, size);
}

void __wrap_free(void *ptr)
{
    if (ptr)
        note_outside("free", -1);
    __real_free(ptr);
}

char *__wrap_strdup(const char *s)
{
    note_outside("strdup", 1);
    return __real_strdup(s);
}

/* ---- the counting, failing allocator ------------------------------------ */

typedef struct fault_alloc {
    geo_allocator hooks;
    bool armed;             /* count (and fail) allocations only while armed */
    unsigned long calls;    /* allocate + reallocate calls while armed */
    unsigned long fail_at;  /* 1-based call to fail; 0: none */
    bool injected;          /* the failure was handed out */
    long live_blocks;
    long long live_bytes;
    unsigned long bad_frees; /* deallocate of a block this allocator did not hand out */
    struct block_header *freed; /* freed blocks, kept until the run ends (see below) */
    pthread_mutex_t lock;   /* the threaded calls allocate from their workers */
} fault_alloc;

/* A free of a block this allocator never handed out; GEO_ALLOC_FAULTS_ABORT=1
 * stops there, for a debugger's backtrace. */
static void note_bad_free(fault_alloc *fa)
{
    fa->bad_frees++;
    if (getenv("GEO_ALLOC_FAULTS_ABORT"))
        abort();
}

/* Each block carries its size and a tag in front, so frees can be checked.
 * Freed blocks stay allocated (tagged as freed) until the run ends, so a
 * second free of one is reported here instead of touching freed memory. */
#define BLOCK_TAG 0x67656f61u
#define FREED_TAG 0x66726565u
typedef struct block_header {
    size_t size;
    struct block_header *next_freed;
    uint32_t tag;
    uint32_t pad[3]; /* keeps the block behind it 16-byte aligned */
} block_header;

static void quarantine(fault_alloc *fa, block_header *h)
{
    h->tag = FREED_TAG;
    h->next_freed = fa->freed;
    fa->freed = h;
}

static void fault_release(fault_alloc *fa)
{
    while (fa->freed) {
        block_header *next = fa->freed->next_freed;
        __real_free(fa->freed);
        fa->freed = next;
    }
    pthread_mutex_destroy(&fa->lock);
}

static bool fault_now(fault_alloc *fa)
{
    if (!fa->armed)
        return false;
    fa->calls++;
    if (fa->fail_at && fa->calls == fa->fail_at) {
        fa->injected = true;
        return true;
    }
    return false;
}

static void *fa_allocate(void *user, size_t size)
{
    fault_alloc *fa = user;
    if (fault_now(fa))
        return NULL;
    if (size > SIZE_MAX - sizeof(block_header))
        return NULL;
    block_header *h = __real_malloc(sizeof *h + size);
    if (!h)
        return NULL;
    h->size = size;
    h->tag = BLOCK_TAG;
    fa->live_blocks++;
    fa->live_bytes += (long long)size;
    return h + 1;
}

static void fa_deallocate(void *user, void *ptr, size_t size)
{
    fault_alloc *fa = user;
    (void)size;
    if (!ptr)
        return;
    block_header *h = (block_header *)ptr - 1;
    if (h->tag != BLOCK_TAG) {
        note_bad_free(fa);
        return;
    }
    fa->live_blocks--;
    fa->live_bytes -= (long long)h->size;
    quarantine(fa, h);
}

static void *fa_reallocate(void *user, void *ptr, size_t old_size, size_t new_size)
{
    fault_alloc *fa = user;
    (void)old_size;
    if (!ptr)
        return fa_allocate(user, new_size);
    block_header *h = (block_header *)ptr - 1;
    if (h->tag != BLOCK_TAG) {
        note_bad_free(fa);
        return NULL;
    }
    if (fault_now(fa))
        return NULL;
    if (new_size > SIZE_MAX - sizeof(block_header))
        return NULL;
    size_t before = h->size;
    block_header *n = __real_malloc(sizeof *n + new_size);
    if (!n)
        return NULL;
    memcpy(n + 1, h + 1, before < new_size ? before : new_size);
    n->size = new_size;
    n->tag = BLOCK_TAG;
    quarantine(fa, h);
    fa->live_bytes += (long long)new_size - (long long)before;
    return n + 1;
}

/* The hooks as the library sees them: one call at a time, whichever
 * thread of a parallel call makes it. */
static void *fa_allocate_locked(void *user, size_t size)
{
    fault_alloc *fa = user;
    pthread_mutex_lock(&fa->lock);
    void *p = fa_allocate(user, size);
    pthread_mutex_unlock(&fa->lock);
    return p;
}

static void fa_deallocate_locked(void *user, void *ptr, size_t size)
{
    fault_alloc *fa = user;
    pthread_mutex_lock(&fa->lock);
    fa_deallocate(user, ptr, size);
    pthread_mutex_unlock(&fa->lock);
}

static void *fa_reallocate_locked(void *user, void *ptr, size_t old_size, size_t new_size)
{
    fault_alloc *fa = user;
    pthread_mutex_lock(&fa->lock);
    void *p = fa_reallocate(user, ptr, old_size, new_size);
    pthread_mutex_unlock(&fa->lock);
    return p;
}

static void fault_init(fault_alloc *fa, unsigned long fail_at)
{
    memset(fa, 0, sizeof *fa);
    pthread_mutex_init(&fa->lock, NULL);
    fa->hooks.allocate = fa_allocate_locked;
    fa->hooks.reallocate = fa_reallocate_locked;
    fa->hooks.deallocate = fa_deallocate_locked;
    fa->hooks.user = fa;
    fa->fail_at = fail_at;
}

/* Brackets the call under test: only its allocations count and may fail. */
static void arm(fault_alloc *fa) { fa->armed = true; }
static void disarm(fault_alloc *fa) { fa->armed = false; }

/* ---- the driver ---------------------------------------------------------- */

/* A case builds its inputs with fa->hooks (unarmed), runs the call under test
 * between arm() and disarm(), releases everything it made and returns the
 * call's status. */
typedef geo_status (*case_body)(fault_alloc *fa, const void *param);

typedef struct fault_case {
    const char *name;
    case_body body;
    const void *param;
    /* The work happens in a C++ backend whose own heap use is allowed (the
     * shim hands its results back through the allocator): calls to the C
     * library allocator are only required to balance. */
    bool backend_heap;
} fault_case;

/* A failure leaves a message of its own: start each run from a known one. */
static const char SENTINEL_PATH[] = "/nonexistent-geo-alloc-faults/sentinel.off";

static void set_sentinel_error(void)
{
    geo_mesh *m = NULL;
    geo_status s = geo_mesh_read(SENTINEL_PATH, NULL, &m, NULL);
    assert_int_not_equal(s, GEO_OK);
}

typedef struct run_result {
    geo_status status;
    bool injected;
    unsigned long calls;
    long live_blocks;
    long long live_bytes;
    unsigned long bad_frees;
    unsigned long outside;
    long outside_live;
    const char *outside_first;
    char message[256];
} run_result;

static void run_once(const fault_case *c, unsigned long fail_at, run_result *r)
{
    fault_alloc fa;
    fault_init(&fa, fail_at);
    set_sentinel_error();
    outside_calls = 0;
    outside_live = 0;
    outside_first = NULL;
    outside_watch = true;
    r->status = c->body(&fa, c->param);
    outside_watch = false;
    r->injected = fa.injected;
    r->calls = fa.calls;
    r->live_blocks = fa.live_blocks;
    r->live_bytes = fa.live_bytes;
    r->bad_frees = fa.bad_frees;
    r->outside = outside_calls;
    r->outside_live = outside_live;
    r->outside_first = outside_first;
    snprintf(r->message, sizeof r->message, "%s", geo_last_error());
    fault_release(&fa);
}

/* What is wrong with a run, or NULL. */
static const char *judge(const run_result *r, bool backend_heap, bool expect_failure, char *buf, size_t size)
{
    if (r->live_blocks || r->live_bytes) {
        snprintf(buf, size, "leaked %ld blocks / %lld bytes through the allocator", r->live_blocks, r->live_bytes);
        return buf;
    }
    if (r->bad_frees) {
        snprintf(buf, size, "%lu frees of blocks not live in the allocator (freed twice or never handed out)",
                 r->bad_frees);
        return buf;
    }
    if (r->outside && !backend_heap) {
        snprintf(buf, size, "%lu calls to the C library allocator (first: %s)", r->outside, r->outside_first);
        return buf;
    }
    if (r->outside_live) {
        snprintf(buf, size, "%ld blocks from the C library allocator left allocated", r->outside_live);
        return buf;
    }
    if (!expect_failure) {
        if (r->status != GEO_OK) {
            snprintf(buf, size, "failed without an injected fault: %s (%s)", r->message,
                     geo_status_name(r->status));
            return buf;
        }
        return NULL;
    }
    if (r->status != GEO_ERR_OUT_OF_MEMORY) {
        snprintf(buf, size, "returned %s instead of out-of-memory (%s)", geo_status_name(r->status), r->message);
        return buf;
    }
    if (!r->message[0] || strstr(r->message, SENTINEL_PATH)) {
        snprintf(buf, size, "out-of-memory without a message of its own");
        return buf;
    }
    return NULL;
}

static void run_case(void **state)
{
    const fault_case *c = *state;
    char why[512];
    run_result counted;
    run_once(c, 0, &counted);
    if (judge(&counted, c->backend_heap, false, why, sizeof why))
        fail_msg("%s, counting run (%lu allocations): %s", c->name, counted.calls, why);
    if (counted.calls == 0) {
        print_message("%s: no allocation to fail (and none outside the allocator)\n", c->name);
        return;
    }
    if (c->backend_heap)
        print_message("%s: %lu allocations inside the C++ backend, all freed\n", c->name, counted.outside);

    unsigned long bad = 0, first_bad = 0;
    char first_why[512] = "";
    for (unsigned long n = 1; n <= counted.calls; n++) {
        run_result r;
        run_once(c, n, &r);
        const char *w = judge(&r, c->backend_heap, r.injected, why, sizeof why);
        if (!w && !r.injected) {
            snprintf(why, sizeof why, "allocation %lu of %lu never happened", n, counted.calls);
            w = why;
        }
        if (w) {
            if (!bad++) {
                first_bad = n;
                snprintf(first_why, sizeof first_why, "%s", w);
            }
            if (getenv("GEO_ALLOC_FAULTS_VERBOSE"))
                print_message("%s: allocation %lu failing: %s\n", c->name, n, w);
        }
    }
    if (bad)
        fail_msg("%s: %lu of %lu failure points wrong; first, allocation %lu: %s", c->name, bad, counted.calls,
                 first_bad, first_why);
    print_message("%s: %lu allocation failure points ok\n", c->name, counted.calls);
}

/* ---- inputs ------------------------------------------------------------- */

static char path_obj[512], path_mtl[512], path_off[512], path_ply_ascii[512], path_ply_binary[512],
    path_stl_ascii[512], path_stl_binary[512], path_drc[512], path_bpt[512];
#ifdef GEO_HAVE_GLTF
static char path_gltf[512], path_glb[512];
#endif

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fputs(text, f) >= 0, 1);
    assert_int_equal(fclose(f), 0);
}

static geo_mesh *small_shape(const geo_allocator *a, geo_shape_kind kind, uint32_t segments)
{
    geo_shape_options o = geo_shape_options_default();
    o.segments = segments;
    o.allocator = a;
    geo_mesh *m = NULL;
    assert_geo_ok(geo_shape_create(kind, &o, &m));
    return m;
}

static int make_inputs(void **state)
{
    (void)state;
    test_tmp_path("alloc_faults.obj", path_obj, sizeof path_obj);
    test_tmp_path("alloc_faults.mtl", path_mtl, sizeof path_mtl);
    write_text(path_obj, "mtllib alloc_faults.mtl\n"
                         "o thing\n"
                         "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n"
                         "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                         "vn 0 0 1\n"
                         "g base\nusemtl red\n"
                         "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
                         "g roof\nusemtl blue\n"
                         "f 1/1/1 2/2/1 5/3/1\nf 2/2/1 3/3/1 5/4/1\n"
                         "l 1 3\np 5\n");
    write_text(path_mtl, "newmtl red\nKd 1 0 0\nmap_Kd red.png\n"
                         "newmtl blue\nKd 0 0 1\nNs 10\n");
    geo_mesh *box = small_shape(NULL, GEO_SHAPE_BOX, 1);
    geo_write_options w = geo_write_options_default();
    test_tmp_path("alloc_faults.off", path_off, sizeof path_off);
    assert_geo_ok(geo_mesh_write(path_off, box, &w));
    test_tmp_path("alloc_faults_ascii.ply", path_ply_ascii, sizeof path_ply_ascii);
    assert_geo_ok(geo_mesh_write(path_ply_ascii, box, &w));
    test_tmp_path("alloc_faults_ascii.stl", path_stl_ascii, sizeof path_stl_ascii);
    assert_geo_ok(geo_mesh_write(path_stl_ascii, box, &w));
    w.binary = true;
    test_tmp_path("alloc_faults_binary.ply", path_ply_binary, sizeof path_ply_binary);
    assert_geo_ok(geo_mesh_write(path_ply_binary, box, &w));
    test_tmp_path("alloc_faults_binary.stl", path_stl_binary, sizeof path_stl_binary);
    assert_geo_ok(geo_mesh_write(path_stl_binary, box, &w));
    test_tmp_path("alloc_faults.drc", path_drc, sizeof path_drc);
    if (geo_draco_available())
        assert_geo_ok(geo_draco_write(path_drc, box, NULL, NULL));
    geo_mesh_destroy(box);
#ifdef GEO_HAVE_GLTF
    /* the OBJ above (materials, a texture, lines, points) as .gltf + .bin and .glb */
    geo_mesh *obj;
    assert_geo_ok(geo_mesh_read(path_obj, NULL, &obj, NULL));
    test_tmp_path("alloc_faults.gltf", path_gltf, sizeof path_gltf);
    assert_geo_ok(geo_mesh_write(path_gltf, obj, NULL));
    test_tmp_path("alloc_faults.glb", path_glb, sizeof path_glb);
    assert_geo_ok(geo_mesh_write(path_glb, obj, NULL));
    geo_mesh_destroy(obj);
#endif

    geo_patch_set *ex = NULL;
    assert_geo_ok(geo_patch_set_example(NULL, &ex));
    test_tmp_path("alloc_faults.bpt", path_bpt, sizeof path_bpt);
    assert_geo_ok(geo_patch_set_write_bpt(path_bpt, ex));
    geo_patch_set_destroy(ex);
    return 0;
}

/* ---- read --------------------------------------------------------------- */

static geo_status case_read(fault_alloc *fa, const void *param)
{
    const char *path = param;
    geo_read_options o = geo_read_options_default();
    o.allocator = &fa->hooks;
    geo_mesh *m = NULL;
    arm(fa);
    geo_status s = geo_mesh_read(path, &o, &m, NULL);
    disarm(fa);
    if (s == GEO_OK)
        geo_mesh_destroy(m);
    return s;
}

static geo_status case_read_memory_off(fault_alloc *fa, const void *param)
{
    (void)param;
    static const char text[] = "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n";
    geo_read_options o = geo_read_options_default();
    o.allocator = &fa->hooks;
    o.format = GEO_FORMAT_OFF;
    geo_mesh *m = NULL;
    arm(fa);
    geo_status s = geo_mesh_read_memory(text, sizeof text - 1, "square.off", &o, &m, NULL);
    disarm(fa);
    if (s == GEO_OK)
        geo_mesh_destroy(m);
    return s;
}

/* ---- simplify ------------------------------------------------------------ */

enum simplify_kind { SIMPLIFY_COLLAPSE, SIMPLIFY_HALFEDGE, SIMPLIFY_WEIGHTS, SIMPLIFY_LEVELS, SIMPLIFY_PROGRESSIVE };
static const int simplify_kinds[] = {SIMPLIFY_COLLAPSE, SIMPLIFY_HALFEDGE, SIMPLIFY_WEIGHTS, SIMPLIFY_LEVELS,
                                     SIMPLIFY_PROGRESSIVE};

static geo_status case_simplify(fault_alloc *fa, const void *param)
{
    int kind = *(const int *)param;
    geo_mesh *m = small_shape(&fa->hooks, GEO_SHAPE_SPHERE, 8);
    geo_lod_options o = geo_lod_options_default();
    o.target_ratio = 0.5;
    if (kind == SIMPLIFY_HALFEDGE)
        o.mode = GEO_LOD_HALFEDGE;
    if (kind == SIMPLIFY_WEIGHTS) {
        o.attribute_weights[0] = 1;
        o.attribute_weights[1] = 0.5f;
    }
    geo_status s;
    if (kind == SIMPLIFY_LEVELS) {
        const double ratios[2] = {0.6, 0.3};
        geo_mesh *levels[2] = {NULL, NULL};
        arm(fa);
        s = geo_lod_simplify_levels(m, &o, ratios, 2, levels, NULL);
        disarm(fa);
        if (s == GEO_OK) {
            geo_mesh_destroy(levels[0]);
            geo_mesh_destroy(levels[1]);
        }
    } else if (kind == SIMPLIFY_PROGRESSIVE) {
        geo_progressive_mesh *pm = NULL;
        arm(fa);
        s = geo_lod_progressive(m, &o, &pm, NULL);
        geo_mesh *level = NULL;
        if (s == GEO_OK) {
            s = geo_progressive_extract(pm, pm->base_vertices + 2, &level);
            geo_mesh_destroy(level);
            geo_progressive_destroy(pm);
        }
        disarm(fa);
    } else {
        arm(fa);
        s = geo_lod_simplify(m, &o, NULL);
        disarm(fa);
    }
    geo_mesh_destroy(m);
    return s;
}

/* ---- tessellate ---------------------------------------------------------- */

static geo_status case_tessellate(fault_alloc *fa, const void *param)
{
    (void)param;
    geo_patch_set *set = NULL;
    geo_tessellate_options o = geo_tessellate_options_default();
    o.level = 2;
    o.uvs = true;
    arm(fa);
    geo_status s = geo_patch_set_read(path_bpt, &fa->hooks, &set);
    geo_mesh *m = NULL;
    if (s == GEO_OK) {
        s = geo_patch_set_tessellate(set, &o, &m, NULL);
        geo_mesh_destroy(m);
        geo_patch_set_destroy(set);
    }
    disarm(fa);
    return s;
}

static geo_status case_pn(fault_alloc *fa, const void *param)
{
    (void)param;
    geo_mesh *m = small_shape(&fa->hooks, GEO_SHAPE_ICOSPHERE, 0);
    geo_pn_options o = geo_pn_options_default();
    o.level = 2;
    geo_mesh *out = NULL;
    arm(fa);
    geo_status s = geo_pn_tessellate(m, &o, &out, NULL);
    disarm(fa);
    if (s == GEO_OK)
        geo_mesh_destroy(out);
    geo_mesh_destroy(m);
    return s;
}

/* ---- compare (threaded: the allocations are the caller's, the queries the pool's) */

static const uint32_t compare_threads[] = {1, 3};

static geo_status case_compare(fault_alloc *fa, const void *param)
{
    geo_mesh *a = small_shape(&fa->hooks, GEO_SHAPE_SPHERE, 12);
    geo_mesh *b = small_shape(&fa->hooks, GEO_SHAPE_ICOSPHERE, 0);
    geo_compare_options o = geo_compare_options_default();
    o.samples = 5000;
    o.threads = *(const uint32_t *)param;
    geo_compare_stats st;
    arm(fa);
    geo_status s = geo_mesh_compare(a, b, &o, &st);
    disarm(fa);
    geo_mesh_destroy(a);
    geo_mesh_destroy(b);
    return s;
}

/* ---- uv ------------------------------------------------------------------ */

static const geo_uv_map uv_maps[] = {GEO_UV_PLANAR, GEO_UV_CYLINDRICAL, GEO_UV_SPHERICAL, GEO_UV_BOX, GEO_UV_LSCM};

static geo_status case_uv(fault_alloc *fa, const void *param)
{
    geo_uv_map map = *(const geo_uv_map *)param;
    /* an open grid for the conformal map (it needs a disk), else a sphere
     * (seams and poles) */
    geo_mesh *m = map == GEO_UV_LSCM ? small_shape(&fa->hooks, GEO_SHAPE_GRID, 3)
                                     : small_shape(&fa->hooks, GEO_SHAPE_SPHERE, 6);
    geo_mesh_drop_attributes(m, GEO_ATTR_UV); /* so every map has the uvs to allocate */
    geo_uv_options o = geo_uv_options_default();
    o.map = map;
    geo_uv_stats st;
    arm(fa);
    geo_status s = geo_mesh_generate_uvs(m, &o, &st);
    if (s == GEO_OK)
        s = geo_uv_measure(m, &st);
    disarm(fa);
    geo_mesh_destroy(m);
    return s;
}

/* ---- triangulate --------------------------------------------------------- */

static const geo_triangulate_method tri_methods[] = {GEO_TRIANGULATE_EAR, GEO_TRIANGULATE_FAN,
                                                     GEO_TRIANGULATE_VECTOR, GEO_TRIANGULATE_CDT};

static geo_status case_triangulate_mesh(fault_alloc *fa, const void *param)
{
    geo_triangulate_method method = *(const geo_triangulate_method *)param;
    geo_mesh *m = NULL;
    assert_geo_ok(geo_mesh_create(&fa->hooks, &m));
    /* an L-shaped hexagon (concave: the vector method splits it) and a quad */
    static const float p[][3] = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}, {3, 0, 0}, {3, 1, 0}};
    for (uint32_t i = 0; i < 8; i++)
        assert_geo_ok(geo_mesh_add_vertex(m, p[i][0], p[i][1], p[i][2], NULL));
    static const uint32_t hexagon[] = {0, 1, 2, 3, 4, 5}, quad[] = {1, 6, 7, 2};
    assert_geo_ok(geo_mesh_add_face(m, hexagon, 6));
    assert_geo_ok(geo_mesh_add_face(m, quad, 4));
    geo_triangulate_options o = geo_triangulate_options_default();
    o.method = method;
    arm(fa);
    geo_status s = geo_mesh_triangulate(m, &o, NULL);
    disarm(fa);
    geo_mesh_destroy(m);
    return s;
}

static geo_status case_triangulate_2d(fault_alloc *fa, const void *param)
{
    geo_triangulate_method method = *(const geo_triangulate_method *)param;
    /* a square with a square hole (ear, cdt) or a concave outline alone (fan, vector) */
    static const double xy[] = {0, 0, 4, 0, 4, 4, 0, 4, 1, 1, 1, 3, 3, 3, 3, 1};
    static const double concave[] = {0, 0, 4, 0, 4, 4, 2, 1, 0, 4};
    static const uint32_t rings[] = {0, 4, 8}, one_ring[] = {0, 5};
    bool holes = method == GEO_TRIANGULATE_EAR || method == GEO_TRIANGULATE_CDT;
    geo_polygon2d poly = holes ? (geo_polygon2d){xy, rings, 2} : (geo_polygon2d){concave, one_ring, 1};
    geo_triangulate_options o = geo_triangulate_options_default();
    o.method = method;
    o.allocator = &fa->hooks;
    geo_triangulation t;
    arm(fa);
    geo_status s = geo_polygon2d_triangulate(&poly, &o, &t, NULL);
    disarm(fa);
    if (s == GEO_OK)
        geo_triangulation_free(&t);
    return s;
}

/* ---- terrain -------------------------------------------------------------- */

static const geo_terrain_method terrain_methods[] = {
    GEO_TERRAIN_FFT,    GEO_TERRAIN_DIAMOND_SQUARE, GEO_TERRAIN_SQUARE_SQUARE, GEO_TERRAIN_MIDPOINT,
    GEO_TERRAIN_PERLIN, GEO_TERRAIN_SIMPLEX,        GEO_TERRAIN_FBM,           GEO_TERRAIN_RIDGED,
    GEO_TERRAIN_TURBULENCE};

static geo_status case_terrain_generate(fault_alloc *fa, const void *param)
{
    geo_terrain_options o = geo_terrain_options_default();
    o.method = *(const geo_terrain_method *)param;
    o.size = 17;
    o.seed = 3;
    o.threads = 3; /* the noise methods: three bands of rows, each allocating on its own worker */
    o.allocator = &fa->hooks;
    geo_heightfield *field = NULL;
    arm(fa);
    geo_status s = geo_terrain_generate(&o, &field, NULL);
    disarm(fa);
    if (s == GEO_OK)
        geo_heightfield_destroy(field);
    return s;
}

static geo_status case_terrain_pyramid(fault_alloc *fa, const void *param)
{
    (void)param;
    geo_terrain_pyramid *p = NULL;
    arm(fa);
    geo_status s = geo_terrain_square_square_pyramid(&fa->hooks, 8, 0, 5, 0, &p);
    disarm(fa);
    if (s == GEO_OK)
        geo_terrain_pyramid_destroy(p);
    return s;
}

enum terrain_step { TERRAIN_THERMAL, TERRAIN_HYDRAULIC, TERRAIN_TO_MESH, TERRAIN_LOD_MESH };
static const int terrain_steps[] = {TERRAIN_THERMAL, TERRAIN_HYDRAULIC, TERRAIN_TO_MESH, TERRAIN_LOD_MESH};

static geo_status case_terrain_step(fault_alloc *fa, const void *param)
{
    int step = *(const int *)param;
    geo_heightfield *field = NULL;
    assert_geo_ok(geo_heightfield_create(&fa->hooks, 17, 17, 0, &field));
    assert_geo_ok(geo_terrain_diamond_square(field, 0, false, 9));
    geo_status s;
    geo_mesh *m = NULL;
    arm(fa);
    switch (step) {
    case TERRAIN_THERMAL: {
        geo_thermal_options o = {.iterations = 3};
        s = geo_terrain_erode_thermal(field, &o);
        break;
    }
    case TERRAIN_HYDRAULIC: {
        geo_hydraulic_options o = {.droplets = 8, .seed = 2};
        s = geo_terrain_erode_hydraulic(field, &o);
        break;
    }
    case TERRAIN_TO_MESH: s = geo_heightfield_to_mesh(field, NULL, &m); break;
    default: {
        geo_terrain_lod_options o = {.eye = {8, 20, 8}, .patch_size = 5};
        s = geo_terrain_lod_mesh(field, &o, &m, NULL, NULL, NULL);
        break;
    }
    }
    disarm(fa);
    if (s == GEO_OK)
        geo_mesh_destroy(m);
    geo_heightfield_destroy(field);
    return s;
}

/* ---- the list ------------------------------------------------------------- */

/* ---- csg ----------------------------------------------------------------- */

/* A box minus an icosahedron that pokes through its faces: the trees, the
 * clipping, the weld and the T-junction repair all allocate. */
static geo_status case_csg(fault_alloc *fa, const void *param)
{
    (void)param;
    geo_mesh *box = small_shape(&fa->hooks, GEO_SHAPE_BOX, 1);
    geo_shape_options o = geo_shape_options_default();
    o.level = GEO_SHAPE_LEVEL_ZERO;
    o.radius = 0.7f;
    o.allocator = &fa->hooks;
    geo_mesh *ico = NULL;
    assert_geo_ok(geo_shape_create(GEO_SHAPE_ICOSPHERE, &o, &ico));
    geo_mesh *out = NULL;
    arm(fa);
    geo_status s = geo_csg(GEO_CSG_DIFFERENCE, box, ico, NULL, &out, NULL);
    disarm(fa);
    if (s == GEO_OK)
        geo_mesh_destroy(out);
    geo_mesh_destroy(box);
    geo_mesh_destroy(ico);
    return s;
}

#define CASE(name_, body_, param_) {name_, body_, param_, false}
#define BACKEND_CASE(name_, body_, param_) {name_, body_, param_, true}
static const fault_case cases[] = {
    CASE("read_obj_mtl", case_read, path_obj),
    CASE("read_off", case_read, path_off),
    CASE("read_off_memory", case_read_memory_off, NULL),
    CASE("read_ply_ascii", case_read, path_ply_ascii),
    CASE("read_ply_binary", case_read, path_ply_binary),
    CASE("read_stl_ascii", case_read, path_stl_ascii),
    CASE("read_stl_binary", case_read, path_stl_binary),
#ifdef GEO_HAVE_DRACO
    CASE("read_drc", case_read, path_drc),
#endif
#ifdef GEO_HAVE_GLTF
    /* jansson allocates its JSON tree from the C library (its allocator
     * hooks are process-wide): balanced, everything else through ours */
    BACKEND_CASE("read_gltf", case_read, path_gltf),
    BACKEND_CASE("read_glb", case_read, path_glb),
#endif
    CASE("simplify_collapse", case_simplify, &simplify_kinds[SIMPLIFY_COLLAPSE]),
    CASE("simplify_halfedge", case_simplify, &simplify_kinds[SIMPLIFY_HALFEDGE]),
    CASE("simplify_attribute_weights", case_simplify, &simplify_kinds[SIMPLIFY_WEIGHTS]),
    CASE("simplify_levels", case_simplify, &simplify_kinds[SIMPLIFY_LEVELS]),
    CASE("simplify_progressive", case_simplify, &simplify_kinds[SIMPLIFY_PROGRESSIVE]),
    CASE("tessellate_patches", case_tessellate, NULL),
    CASE("pn_triangles", case_pn, NULL),
    CASE("csg_difference", case_csg, NULL),
    CASE("compare_1_thread", case_compare, &compare_threads[0]),
    CASE("compare_3_threads", case_compare, &compare_threads[1]),
    CASE("uv_planar", case_uv, &uv_maps[0]),
    CASE("uv_cylindrical", case_uv, &uv_maps[1]),
    CASE("uv_spherical", case_uv, &uv_maps[2]),
    CASE("uv_box", case_uv, &uv_maps[3]),
#ifdef GEO_HAVE_CGAL_UV
    BACKEND_CASE("uv_lscm", case_uv, &uv_maps[4]),
#endif
    CASE("triangulate_mesh_ear", case_triangulate_mesh, &tri_methods[0]),
    CASE("triangulate_mesh_fan", case_triangulate_mesh, &tri_methods[1]),
    CASE("triangulate_mesh_vector", case_triangulate_mesh, &tri_methods[2]),
#ifdef GEO_HAVE_CGAL
    CASE("triangulate_mesh_cdt", case_triangulate_mesh, &tri_methods[3]),
#endif
    CASE("triangulate_2d_ear", case_triangulate_2d, &tri_methods[0]),
    CASE("triangulate_2d_fan", case_triangulate_2d, &tri_methods[1]),
    CASE("triangulate_2d_vector", case_triangulate_2d, &tri_methods[2]),
#ifdef GEO_HAVE_CGAL
    CASE("triangulate_2d_cdt", case_triangulate_2d, &tri_methods[3]),
#endif
#ifdef GEO_HAVE_FFTW
    CASE("terrain_fft", case_terrain_generate, &terrain_methods[0]),
#endif
    CASE("terrain_diamond_square", case_terrain_generate, &terrain_methods[1]),
    CASE("terrain_square_square", case_terrain_generate, &terrain_methods[2]),
    CASE("terrain_midpoint", case_terrain_generate, &terrain_methods[3]),
    CASE("terrain_perlin", case_terrain_generate, &terrain_methods[4]),
    CASE("terrain_simplex", case_terrain_generate, &terrain_methods[5]),
    CASE("terrain_fbm", case_terrain_generate, &terrain_methods[6]),
    CASE("terrain_ridged", case_terrain_generate, &terrain_methods[7]),
    CASE("terrain_turbulence", case_terrain_generate, &terrain_methods[8]),
    CASE("terrain_pyramid", case_terrain_pyramid, NULL),
    CASE("terrain_erode_thermal", case_terrain_step, &terrain_steps[TERRAIN_THERMAL]),
    CASE("terrain_erode_hydraulic", case_terrain_step, &terrain_steps[TERRAIN_HYDRAULIC]),
    CASE("terrain_to_mesh", case_terrain_step, &terrain_steps[TERRAIN_TO_MESH]),
    CASE("terrain_lod_mesh", case_terrain_step, &terrain_steps[TERRAIN_LOD_MESH]),
};
#define CASE_COUNT (sizeof cases / sizeof cases[0])

int main(void)
{
    struct CMUnitTest tests[CASE_COUNT];
    for (size_t i = 0; i < CASE_COUNT; i++) {
        tests[i] = (struct CMUnitTest){cases[i].name, run_case, NULL, NULL, (void *)(uintptr_t)&cases[i]};
    }
    return cmocka_run_group_tests(tests, make_inputs, NULL);
}
