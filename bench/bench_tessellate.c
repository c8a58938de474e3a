/* Tessellation and subdivision throughput, libgeo against its peers in the same run:
 *  - Newell's teapot at N = 8, 64, 256: direct (Bernstein), de Casteljau, Horner and
 *    forward differencing against GLU's NURBS tessellator (callback mode, no GL context),
 *    positions only on both sides; plus libgeo's whole tessellator (normals, weld, mesh) with its
 *    peak memory and GLU's, each from one call in a forked child.
 *    A "point" is one grid position (x, y, z); GLU's count is its vertex callbacks.
 *    The grid rows write into one reused patch-sized buffer (warm: the first touch of
 *    fresh pages costs more than computing them); the "cold" row maps fresh pages for
 *    all patches' grids on every call, page faults included;
 *  - one cubic at N = 4096 by forward differencing: speed and error against direct;
 *  - PN triangles: grid points per second;
 *  - uniform Catmull-Clark / Loop: the C implementation against OpenSubdiv Far,
 *    CPU time and peak memory (each measured in a forked child).
 * Times are CPU seconds (user + sys), medians of several runs, with freed memory kept
 * for reuse (warm); peak memory is the RSS growth of one run in a fresh-heap child. */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE /* wait4 */
#include <GL/glu.h>
#include <malloc.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "benchutil.h"
#include "geo/curve.h"
#include "geo/opensubdiv.h"
#include "geo/patch.h"
#include "geo/pn.h"
#include "geo/subdivide.h"

#define RUNS 5

static volatile float sink;

/* ---- GLU NURBS in tessellator mode --------------------------------------------- */

typedef struct glu_capture {
    uint64_t vertices;
    float *keep; /* optional sample of emitted vertices for the error check */
    uint32_t kept, keep_cap, stride, seen;
    uint32_t patch;
    uint32_t *keep_patch;
} glu_capture;

static void GLAPIENTRY glu_vertex(GLfloat *v, void *user)
{
    glu_capture *c = user;
    c->vertices++;
    sink += v[0];
    if (c->keep && c->seen++ % c->stride == 0 && c->kept < c->keep_cap) {
        memcpy(c->keep + (size_t)c->kept * 3, v, 12);
        c->keep_patch[c->kept] = c->patch;
        c->kept++;
    }
}
static void GLAPIENTRY glu_begin(GLenum type, void *user) { (void)type; (void)user; }
static void GLAPIENTRY glu_end(void *user) { (void)user; }

static void glu_tessellate(GLUnurbs *nurb, const geo_patch_set *set, const float *ctl, uint32_t n, glu_capture *cap)
{
    static GLfloat knots[8] = {0, 0, 0, 0, 1, 1, 1, 1};
    gluNurbsProperty(nurb, GLU_U_STEP, (GLfloat)n);
    gluNurbsProperty(nurb, GLU_V_STEP, (GLfloat)n);
    gluNurbsCallbackData(nurb, cap);
    for (uint32_t p = 0; p < set->patch_count; p++) {
        cap->patch = p;
        gluBeginSurface(nurb);
        /* control[i][j], i along u: s (u) stride 12 floats, t (v) stride 3 */
        gluNurbsSurface(nurb, 8, knots, 8, knots, 12, 3, (GLfloat *)(ctl + (size_t)p * 48), 4, 4, GL_MAP2_VERTEX_3);
        gluEndSurface(nurb);
    }
}

static GLUnurbs *glu_create(void)
{
    GLUnurbs *nurb = gluNewNurbsRenderer();
    gluNurbsProperty(nurb, GLU_NURBS_MODE, GLU_NURBS_TESSELLATOR);
    gluNurbsProperty(nurb, GLU_SAMPLING_METHOD, GLU_DOMAIN_DISTANCE);
    gluNurbsProperty(nurb, GLU_AUTO_LOAD_MATRIX, GL_FALSE);
    gluNurbsProperty(nurb, GLU_CULLING, GL_FALSE);
    gluNurbsProperty(nurb, GLU_DISPLAY_MODE, GLU_FILL);
    gluNurbsCallback(nurb, GLU_NURBS_BEGIN_DATA, (void (*)(void))glu_begin);
    gluNurbsCallback(nurb, GLU_NURBS_VERTEX_DATA, (void (*)(void))glu_vertex);
    gluNurbsCallback(nurb, GLU_NURBS_END_DATA, (void (*)(void))glu_end);
    return nurb;
}

/* ---- measuring ---------------------------------------------------------------------- */

static double extent_of(const geo_patch_set *s)
{
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (size_t i = 0; i < (size_t)s->patch_count * 16; i++)
        for (int d = 0; d < 3; d++) {
            lo[d] = fmin(lo[d], s->control[i * 3 + d]);
            hi[d] = fmax(hi[d], s->control[i * 3 + d]);
        }
    return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

/* Max deviation of a grid from the double-precision Bernstein sum. */
static double grid_error(const geo_patch_set *s, uint32_t p, uint32_t n, const float *grid)
{
    double worst = 0;
    uint32_t step = n > 64 ? 7 : 1;
    for (uint32_t k = 0; k <= n; k += step)
        for (uint32_t i = 0; i <= n; i += step) {
            double q[3];
            geo_patch_evaluate(s, p, (double)i / n, (double)k / n, q, NULL);
            const float *g = grid + ((size_t)k * (n + 1) + i) * 3;
            for (int d = 0; d < 3; d++)
                worst = fmax(worst, fabs(q[d] - g[d]));
        }
    return worst;
}

/* Runs `fn` RUNS times, each repeated until it used >= 30 ms of CPU; median CPU seconds per call. */
typedef void (*work_fn)(void *ctx);
static double measure(work_fn fn, void *ctx)
{
    double t[RUNS];
    for (int r = 0; r < RUNS; r++) {
        /* batches that double, so reading the clock (a system call) stays out of short calls */
        uint64_t reps = 0, batch = 1;
        double t0 = geo_cpu_seconds(), t1;
        do {
            for (uint64_t i = 0; i < batch; i++)
                fn(ctx);
            reps += batch;
            batch *= 2;
            t1 = geo_cpu_seconds();
        } while (t1 - t0 < 0.03);
        t[r] = (t1 - t0) / (double)reps;
    }
    return bench_median(t, RUNS);
}

typedef struct grid_ctx {
    const geo_patch_set *set;
    uint32_t n;
    geo_eval_method method;
    float *grid;
    uint32_t chunk; /* patches per geo_patch_grids call, their grids side by side in `grid` */
} grid_ctx;

/* Patches per call whose grids fit in 256 KB (at least one): a warm buffer
 * that stays in cache, and per-call tables shared where patches are small. */
static uint32_t grid_chunk(uint32_t n, uint32_t patches)
{
    size_t per = (size_t)(n + 1) * (n + 1) * 3, c = 65536 / per;
    return c < 1 ? 1 : c > patches ? patches : (uint32_t)c;
}

static void run_grid(void *c)
{
    grid_ctx *g = c;
    for (uint32_t p = 0; p < g->set->patch_count; p += g->chunk) {
        uint32_t left = g->set->patch_count - p;
        geo_patch_grids(g->set, p, left < g->chunk ? left : g->chunk, g->n, g->n, g->method, g->grid);
    }
    sink += g->grid[3];
}

/* All patches' grids into freshly mapped pages, unmapped after: first-touch cost included. */
static void run_grid_cold(void *c)
{
    grid_ctx *g = c;
    size_t per = (size_t)(g->n + 1) * (g->n + 1) * 3, bytes = per * g->set->patch_count * sizeof(float);
    float *all = mmap(NULL, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (all == MAP_FAILED)
        return;
    geo_patch_grids(g->set, 0, g->set->patch_count, g->n, g->n, g->method, all);
    sink += all[3];
    munmap(all, bytes);
}

typedef struct tess_ctx {
    const geo_patch_set *set;
    uint32_t n;
} tess_ctx;

static void run_tessellate(void *c)
{
    tess_ctx *t = c;
    geo_tessellate_options o = geo_tessellate_options_default();
    o.level = t->n;
    geo_mesh *m;
    if (geo_patch_set_tessellate(t->set, &o, &m, NULL) == GEO_OK) {
        sink += m->positions[0];
        geo_mesh_destroy(m);
    }
}

static double proc_status_kb(const char *field);

/* Peak RSS growth (MB) of one call of fn in a forked child: the child hands
 * the inherited free heap back, maps large blocks afresh, resets its
 * high-water mark (clear_refs 5) and reports VmHWM minus its RSS before the
 * call. */
static double fork_peak_mb(work_fn fn, void *ctx)
{
    int fd[2];
    if (pipe(fd) != 0)
        return -1;
    pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        malloc_trim(0);
        mallopt(M_MMAP_THRESHOLD, 64 * 1024);
        FILE *c = fopen("/proc/self/clear_refs", "w");
        if (c) {
            fputs("5", c);
            fclose(c);
        }
        double base = proc_status_kb("VmRSS:");
        fn(ctx);
        double mb = (proc_status_kb("VmHWM:") - base) / 1024.0;
        if (write(fd[1], &mb, sizeof mb) != (ssize_t)sizeof mb)
            _exit(1);
        _exit(0);
    }
    close(fd[1]);
    double mb = -1;
    if (read(fd[0], &mb, sizeof mb) != (ssize_t)sizeof mb)
        mb = -1;
    close(fd[0]);
    int status;
    waitpid(pid, &status, 0);
    return mb;
}

typedef struct glu_ctx {
    GLUnurbs *nurb;
    const geo_patch_set *set;
    const float *ctl;
    uint32_t n;
    uint64_t vertices;
} glu_ctx;

static void run_glu(void *c)
{
    glu_ctx *g = c;
    glu_capture cap;
    memset(&cap, 0, sizeof cap);
    glu_tessellate(g->nurb, g->set, g->ctl, g->n, &cap);
    g->vertices = cap.vertices;
}

static void bench_patches(const geo_patch_set *set, const char *name)
{
    const uint32_t levels[] = {8, 64, 256};
    double extent = extent_of(set);
    float *ctl = malloc((size_t)set->patch_count * 48 * sizeof(float));
    for (size_t i = 0; i < (size_t)set->patch_count * 48; i++)
        ctl[i] = (float)set->control[i];
    GLUnurbs *nurb = glu_create();
    printf("\n%s: %u bicubic patches, extent %.3f; M points/s = grid positions (patches x (N+1)^2, xyz float)\n"
           "per CPU second, single thread; warm = output buffer reused (patches batched per geo_patch_grids\n"
           "call up to 256 KB of grids), cold = all patches in one call into fresh pages;\n"
           "normals: only the mesh row (normals from both partial derivatives, weld, faces)\n",
           name, set->patch_count, extent);
    printf("%-6s %-28s %12s %14s %12s %10s\n", "N", "method", "ms/call", "M points/s", "max error", "vs GLU");
    for (int li = 0; li < 3; li++) {
        uint32_t n = levels[li];
        uint64_t points = (uint64_t)set->patch_count * (n + 1) * (n + 1);
        glu_ctx gc = {nurb, set, ctl, n, 0};
        double t_glu = measure(run_glu, &gc);
        /* GLU's error: emitted vertices against the nearest exact grid point of their patch */
        glu_capture cap;
        memset(&cap, 0, sizeof cap);
        cap.keep_cap = 400;
        cap.keep = malloc(cap.keep_cap * 12);
        cap.keep_patch = malloc(cap.keep_cap * 4);
        cap.stride = (uint32_t)(gc.vertices / cap.keep_cap + 1);
        glu_tessellate(nurb, set, ctl, n, &cap);
        double glu_err = 0;
        for (uint32_t k = 0; k < cap.kept; k++) {
            double best = 1e300;
            for (uint32_t j = 0; j <= n; j++)
                for (uint32_t i = 0; i <= n; i++) {
                    double q[3], d = 0;
                    geo_patch_evaluate(set, cap.keep_patch[k], (double)i / n, (double)j / n, q, NULL);
                    for (int c = 0; c < 3; c++)
                        d += (q[c] - cap.keep[k * 3 + c]) * (q[c] - cap.keep[k * 3 + c]);
                    best = fmin(best, d);
                }
            glu_err = fmax(glu_err, sqrt(best));
        }
        free(cap.keep);
        free(cap.keep_patch);
        printf("%-6u %-28s %12.3f %14.1f %12.2e %10s   (%llu vertex callbacks)\n", n, "GLU gluNurbsSurface", t_glu * 1e3,
               points / t_glu / 1e6, glu_err, "1.00x", (unsigned long long)gc.vertices);

        uint32_t chunk = grid_chunk(n, set->patch_count);
        float *grid = malloc((size_t)(n + 1) * (n + 1) * 12 * chunk);
        static const struct { geo_eval_method m; const char *name; } methods[] = {
            {GEO_EVAL_BERNSTEIN, "libgeo direct (Bernstein)"},
            {GEO_EVAL_CASTELJAU, "libgeo de Casteljau"},
            {GEO_EVAL_HORNER, "libgeo Horner"},
            {GEO_EVAL_FORWARD_DIFFERENCE, "libgeo forward diff. (warm)"}};
        for (int mi = 0; mi < 4; mi++) {
            grid_ctx g = {set, n, methods[mi].m, grid, chunk};
            double t = measure(run_grid, &g);
            double err = 0;
            for (uint32_t p = 0; p < set->patch_count; p++) {
                geo_patch_grid(set, p, n, n, methods[mi].m, grid);
                err = fmax(err, grid_error(set, p, n, grid));
            }
            printf("%-6u %-28s %12.3f %14.1f %12.2e %9.1fx\n", n, methods[mi].name, t * 1e3, points / t / 1e6, err,
                   t_glu / t);
            if (methods[mi].m == GEO_EVAL_FORWARD_DIFFERENCE) {
                double tc = measure(run_grid_cold, &g);
                printf("%-6u %-28s %12.3f %14.1f %12s %9.1fx   (%.2f MB of fresh pages per call)\n", n,
                       "libgeo FD, cold pages", tc * 1e3, points / tc / 1e6, "(=FD)", t_glu / tc,
                       points * 12.0 / 1e6);
            }
        }
        tess_ctx tc = {set, n};
        double t = measure(run_tessellate, &tc);
        /* the mesh's own bytes: positions, normals, triangle indices and offsets */
        geo_tessellate_options to = geo_tessellate_options_default();
        to.level = n;
        geo_mesh *tm = NULL;
        double out_mb = 0;
        if (geo_patch_set_tessellate(set, &to, &tm, NULL) == GEO_OK)
            out_mb = ((double)tm->vertex_count * 24 + (double)tm->face_offsets[tm->face_count] * 4 +
                      ((double)tm->face_count + 1) * 4) / 1e6;
        geo_mesh_destroy(tm);
        printf("%-6u %-28s %12.3f %14.1f %12s %9.1fx   (peak +%.1f MB, output %.1f MB; GLU peak +%.1f MB)\n", n,
               "libgeo tessellate (mesh)", t * 1e3, points / t / 1e6, "(=FD)", t_glu / t,
               fork_peak_mb(run_tessellate, &tc), out_mb, fork_peak_mb(run_glu, &gc));
        free(grid);
    }
    /* the forward differences run down the rows: 4096 rows is the long case */
    {
        uint32_t nu = 16, nv = 4096;
        float *grid = malloc((size_t)(nu + 1) * (nv + 1) * 12);
        double err = 0;
        for (uint32_t p = 0; p < set->patch_count; p++) {
            geo_patch_grid(set, p, nu, nv, GEO_EVAL_FORWARD_DIFFERENCE, grid);
            for (uint32_t k = 0; k <= nv; k += 3)
                for (uint32_t i = 0; i <= nu; i++) {
                    double q[3];
                    geo_patch_evaluate(set, p, (double)i / nu, (double)k / nv, q, NULL);
                    for (int d = 0; d < 3; d++)
                        err = fmax(err, fabs(q[d] - grid[((size_t)k * (nu + 1) + i) * 3 + d]));
                }
        }
        printf("%-6s %-28s %12s %14s %12.2e\n", "16x4096", "libgeo forward differencing", "", "", err);
        free(grid);
    }
    printf("error bound: 2e-6 x extent = %.2e\n", 2e-6 * extent);
    gluDeleteNurbsRenderer(nurb);
    free(ctl);
}

/* ---- one curve ---------------------------------------------------------------------- */

typedef struct curve_ctx {
    const double *a;
    uint32_t n;
    float *out;
    int naive;
} curve_ctx;

/* The book's loop accumulated in float, as a reference for speed and drift. */
static void naive_float_fd(const double *a, uint32_t n, float *out)
{
    float h = 1.0f / (float)n;
    float f[3], d1[3], d2[3], d3[3];
    for (int c = 0; c < 3; c++) {
        float A = (float)a[9 + c], B = (float)a[6 + c], C = (float)a[3 + c], D = (float)a[c];
        f[c] = D;
        d1[c] = A * h * h * h + B * h * h + C * h;
        d2[c] = 6 * A * h * h * h + 2 * B * h * h;
        d3[c] = 6 * A * h * h * h;
    }
    for (uint32_t i = 0; i <= n; i++) {
        for (int c = 0; c < 3; c++) {
            out[i * 3 + c] = f[c];
            f[c] += d1[c];
            d1[c] += d2[c];
            d2[c] += d3[c];
        }
    }
}

static void run_curve(void *c)
{
    curve_ctx *k = c;
    if (k->naive)
        naive_float_fd(k->a, k->n, k->out);
    else
        geo_power_forward_difference(k->a, 3, k->n, k->out);
    sink += k->out[k->n * 3];
}

static void bench_curve(void)
{
    const double b[12] = {0, 0, 0, 1.3, 4.1, -2, 3.7, -3.3, 2.5, 5, 1, 0.5};
    double a[12];
    geo_bezier_to_power(b, 3, a);
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (int i = 0; i < 4; i++)
        for (int d = 0; d < 3; d++) {
            lo[d] = fmin(lo[d], b[i * 3 + d]);
            hi[d] = fmax(hi[d], b[i * 3 + d]);
        }
    double extent = sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
    printf("\none cubic, forward differencing, single thread (extent %.3f, bound 2e-6 x extent = %.2e)\n", extent,
           2e-6 * extent);
    printf("%-8s %-34s %14s %14s\n", "N", "method", "M points/s", "max error");
    const uint32_t ns[] = {4096, 65536};
    for (int ni = 0; ni < 2; ni++) {
        uint32_t n = ns[ni];
        float *out = malloc(((size_t)n + 1) * 12);
        for (int naive = 1; naive >= 0; naive--) {
            curve_ctx k = {a, n, out, naive};
            double t = measure(run_curve, &k);
            run_curve(&k);
            double err = 0;
            for (uint32_t i = 0; i <= n; i++) {
                double q[3];
                geo_bezier_eval_casteljau(b, 3, (double)i / n, q);
                for (int d = 0; d < 3; d++)
                    err = fmax(err, fabs(q[d] - out[i * 3 + d]));
            }
            printf("%-8u %-34s %14.1f %14.2e\n", n, naive ? "float accumulation (book's loop)" : "libgeo (restarted, 4-point SIMD)",
                   (n + 1) / t / 1e6, err);
        }
        free(out);
    }
}

/* ---- PN triangles ------------------------------------------------------------------ */

typedef struct pn_ctx {
    geo_pn_triangle *tris;
    uint32_t count, level;
    float *pos, *nrm;
} pn_ctx;

static void run_pn(void *c)
{
    pn_ctx *p = c;
    for (uint32_t t = 0; t < p->count; t++)
        geo_pn_grid(&p->tris[t], p->level, p->pos, p->nrm);
    sink += p->pos[0];
}

static void bench_pn(void)
{
    printf("\nPN triangles (Vlachos et al.), geo_pn_grid, single thread, output buffers reused; M points/s =\n"
           "grid points ((L+1)(L+2)/2 per triangle) per CPU second, with or without their unit normals\n");
    printf("%-6s %-20s %14s %14s\n", "level", "output", "M points/s", "vs direct");
    uint32_t count = 64;
    geo_pn_triangle *tris = malloc(count * sizeof *tris);
    for (uint32_t t = 0; t < count; t++) {
        float p[9] = {0, 0, 0, 1, 0, 0.1f * (float)(t % 5), 0, 1, -0.05f * (float)(t % 3)};
        float n[9] = {0.1f, 0, 1, -0.2f, 0.1f, 1, 0, -0.3f, 1};
        geo_pn_control_points(p, n, &tris[t]);
    }
    const uint32_t levels[] = {8, 32, 128};
    for (int li = 0; li < 3; li++) {
        uint32_t L = levels[li];
        size_t per = (size_t)(L + 1) * (L + 2) / 2;
        float *pos = malloc(per * 12), *nrm = malloc(per * 12);
        /* direct evaluation of the paper's sums, as the reference */
        double td;
        {
            double t0 = geo_cpu_seconds(), t1;
            uint32_t reps = 0;
            do {
                for (uint32_t t = 0; t < count; t++)
                    for (uint32_t j = 0; j <= L; j++)
                        for (uint32_t i = 0; i + j <= L; i++) {
                            double q[3], qn[3];
                            geo_pn_evaluate(&tris[t], (double)i / L, (double)j / L, q, qn);
                            sink += (float)(q[0] + qn[0]);
                        }
                reps++;
                t1 = geo_cpu_seconds();
            } while (t1 - t0 < 0.1);
            td = (t1 - t0) / reps;
        }
        for (int with_normals = 0; with_normals < 2; with_normals++) {
            pn_ctx c = {tris, count, L, pos, with_normals ? nrm : NULL};
            double t = measure(run_pn, &c);
            printf("%-6u %-20s %14.1f %13.1fx\n", L, with_normals ? "positions + normals" : "positions", count * per / t / 1e6,
                   td / t);
        }
        printf("%-6u %-20s %14.1f %14s\n", L, "direct (both)", count * per / td / 1e6, "1.0x");
        free(pos);
        free(nrm);
    }
    free(tris);
}

/* ---- subdivision ------------------------------------------------------------------------ */

typedef struct subdiv_job {
    const geo_mesh *mesh;
    geo_subdivision_scheme scheme;
    uint32_t level;
    geo_subdivision_backend backend;
} subdiv_job;

static void run_subdiv(void *c)
{
    subdiv_job *j = c;
    geo_subdivide_options o = geo_subdivide_options_default();
    o.scheme = j->scheme;
    o.level = j->level;
    o.backend = j->backend;
    geo_mesh *m;
    if (geo_mesh_subdivide(j->mesh, &o, &m, NULL) == GEO_OK) {
        sink += m->positions[0];
        geo_mesh_destroy(m);
    }
}

static double proc_status_kb(const char *field)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    double kb = 0;
    size_t n = strlen(field);
    while (f && fgets(line, sizeof line, f))
        if (strncmp(line, field, n) == 0)
            kb = atof(line + n);
    if (f)
        fclose(f);
    return kb;
}

static void bench_subdivision(const geo_patch_set *set)
{
    printf("\nuniform subdivision: libgeo C vs OpenSubdiv Far (both through geo_mesh_subdivide, same input/output)\n");
    if (!geo_opensubdiv_available())
        printf("(built without OpenSubdiv: C only)\n");
    geo_tessellate_options to = geo_tessellate_options_default();
    to.level = 12;
    geo_mesh *m;
    if (geo_patch_set_tessellate(set, &to, &m, NULL) != GEO_OK)
        return;
    printf("input: %u vertices, %u triangles\n", m->vertex_count, m->face_count);
    printf("%-10s %-6s %-12s %12s %14s %12s %10s %10s\n", "scheme", "level", "backend", "ms", "M faces/s", "peak MB",
           "time/osd", "mem/osd");
    for (int scheme = 0; scheme < 2; scheme++)
        for (uint32_t level = 2; level <= 3; level++) {
            uint64_t faces = geo_subdivide_estimate(m, (geo_subdivision_scheme)scheme, level);
            double t[2] = {0, 0}, mem[2] = {0, 0};
            for (int b = 0; b < 2; b++) {
                if (b == 1 && !geo_opensubdiv_available())
                    break;
                subdiv_job j = {m, (geo_subdivision_scheme)scheme, level,
                                b ? GEO_SUBDIVISION_OPENSUBDIV : GEO_SUBDIVISION_BUILTIN};
                t[b] = measure(run_subdiv, &j);
                mem[b] = fork_peak_mb(run_subdiv, &j);
            }
            for (int b = 0; b < 2; b++) {
                if (b == 1 && !geo_opensubdiv_available())
                    break;
                char rt[16] = "-", rm[16] = "-";
                if (t[1] > 0) {
                    snprintf(rt, sizeof rt, "%.2fx", t[b] / t[1]);
                    snprintf(rm, sizeof rm, "%.2fx", mem[1] > 0 ? mem[b] / mem[1] : 0.0);
                }
                printf("%-10s %-6u %-12s %12.2f %14.2f %12.1f %10s %10s\n", scheme ? "loop" : "catmark", level,
                       b ? "opensubdiv" : "libgeo C", t[b] * 1e3, faces / t[b] / 1e6, mem[b], rt, rm);
            }
        }
    geo_mesh_destroy(m);
}

/* bench_tessellate [curve|patches|pn|subdivision...]: all sections when none are named. */
static bool wanted(int argc, char **argv, const char *section)
{
    if (argc < 2)
        return true;
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], section) == 0)
            return true;
    return false;
}

int main(int argc, char **argv)
{
    /* Freed memory stays in the process and is reused, as in an application
     * that tessellates repeatedly: glibc's default would sometimes return it
     * and sometimes not, and page faults are costly and erratic on a VM. */
    mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    const char *root = getenv("GEO_SHARED_DATA");
    char path[4096];
    geo_patch_set *set = NULL;
    const char *name = "built-in patch sheet";
    if (root) {
        snprintf(path, sizeof path, "%s/patches/teapot", root);
        if (geo_patch_set_read(path, NULL, &set) == GEO_OK)
            name = "Newell's teapot";
    }
    if (!set && geo_patch_set_example(NULL, &set) != GEO_OK) {
        fprintf(stderr, "bench_tessellate: %s\n", geo_last_error());
        return 1;
    }
    if (wanted(argc, argv, "curve"))
        bench_curve();
    if (wanted(argc, argv, "patches"))
        bench_patches(set, name);
    if (wanted(argc, argv, "pn"))
        bench_pn();
    if (wanted(argc, argv, "subdivision"))
        bench_subdivision(set);
    geo_patch_set_destroy(set);
    return 0;
}
