/* Rendering benchmark: the 1.2 M-triangle thumbnail `geo render` makes end to
 * end (CPU-s medians and peak RSS of the whole process, llvmpipe threads
 * included), beside f3d when it is installed (run under xvfb-run: it needs a
 * display); the same path in phases in-process; the interactive frame time
 * on that mesh (still frames, and the one-sample and simplified frames
 * geo-view draws while the camera moves); geo-view's own loop under Xvfb
 * (moving, still and reused frames, from its `timing` script command); and
 * vertex cache order against meshoptimizer (ACMR / ATVR on a 16-entry FIFO,
 * and the time each optimiser takes).
 *
 * The mesh is CGAL's bunny00 refined twice with Loop subdivision (cached as
 * binary PLY), or the file given as the first argument. GEO_BENCH_GEO names
 * the geo executable (default: ../cli/geo beside this binary).
 */
#define _DEFAULT_SOURCE /* wait4 */
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "benchutil.h"
#include "geo/geo.h"
#ifdef GEO_BENCH_HAVE_MESHOPT
#include <meshoptimizer.h>
#endif
#ifdef GEO_BENCH_HAVE_RENDER
#include "gl.h"
#include "render.h"
#endif

enum { RUNS = 7 };

static bool exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Loop level 2 of bunny00 (1 206 528 triangles), made once. */
static bool make_input(char *path, size_t size)
{
    snprintf(path, size, "%s/bunny00_loop2.ply", bench_cache_dir());
    if (exists(path))
        return true;
    char off[PATH_MAX];
    snprintf(off, sizeof off, "%s/cgal/data/meshes/bunny00.off", bench_cache_dir());
    if (!exists(off)) {
        char cmd[2 * PATH_MAX];
        snprintf(cmd, sizeof cmd, "mkdir -p '%s/cgal' && tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C '%s/cgal' "
                                  "data/meshes/bunny00.off",
                 bench_cache_dir(), bench_cache_dir());
        if (system(cmd) != 0 || !exists(off))
            return false;
    }
    geo_mesh *m, *fine;
    if (geo_mesh_read(off, NULL, &m, NULL))
        return false;
    geo_subdivide_options o = geo_subdivide_options_default();
    o.scheme = GEO_SUBDIVISION_LOOP;
    o.level = 2;
    geo_status s = geo_mesh_subdivide(m, &o, &fine, NULL);
    geo_mesh_destroy(m);
    if (s)
        return false;
    s = geo_mesh_write(path, fine, NULL);
    geo_mesh_destroy(fine);
    return s == GEO_OK;
}

/* Runs argv to completion; CPU-s (user+sys, all threads) and peak RSS of the child. */
static bool run_child(char *const argv[], double *cpu, double *rss_mb)
{
    fflush(stdout); /* or the child's copy of the buffer is printed again */
    pid_t pid = fork();
    if (pid < 0)
        return false;
    if (pid == 0) {
        if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr))
            _exit(127);
        execvp(argv[0], argv);
        _exit(127);
    }
    int status;
    struct rusage u;
    if (wait4(pid, &status, 0, &u) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return false;
    *cpu = u.ru_utime.tv_sec + u.ru_utime.tv_usec * 1e-6 + u.ru_stime.tv_sec + u.ru_stime.tv_usec * 1e-6;
    *rss_mb = u.ru_maxrss / 1024.0;
    return true;
}

static const char *find_geo(void)
{
    static char path[PATH_MAX];
    const char *env = getenv("GEO_BENCH_GEO");
    if (env)
        return env;
    ssize_t n = readlink("/proc/self/exe", path, sizeof path - 32);
    if (n <= 0)
        return "geo";
    path[n] = 0;
    char *slash = strrchr(path, '/');
    if (slash)
        *slash = 0;
    slash = strrchr(path, '/');
    if (slash)
        *slash = 0;
    strcat(path, "/cli/geo");
    return path;
}

static bool on_path(const char *name)
{
    char cmd[256];
    snprintf(cmd, sizeof cmd, "command -v %s >/dev/null 2>&1", name);
    return system(cmd) == 0;
}

typedef struct row {
    const char *name;
    double cpu[RUNS], rss, min;
    int ok;
} row;

static void measure(row *r, char *const argv[])
{
    r->ok = 0;
    r->rss = 0;
    for (int i = 0; i < RUNS; i++) {
        double cpu, rss;
        if (!run_child(argv, &cpu, &rss))
            return;
        r->cpu[i] = cpu;
        if (rss > r->rss)
            r->rss = rss;
        if (i == 0 || cpu < r->min)
            r->min = cpu;
    }
    r->ok = 1;
}

static void end_to_end(const char *input)
{
    const char *geo = find_geo();
    char out[PATH_MAX];
    snprintf(out, sizeof out, "%s/bench_render.png", bench_cache_dir());
    printf("-- end to end, 512x512 thumbnail of %s (%d runs, CPU-s = user+sys of the process)\n", input, RUNS);
    char *geo_default[] = {(char *)geo, "render", (char *)input, "-o", out, "-q", NULL};
    char *geo_nomsaa[] = {(char *)geo, "render", (char *)input, "-o", out, "-q", "--samples", "0", NULL};
    char *geo_osmesa[] = {(char *)geo, "render", (char *)input, "-o", out, "-q", "--backend", "osmesa", NULL};
    char *f3d[] = {"xvfb-run", "-a", "f3d", "--resolution=512,512", "--output", out, (char *)input, NULL};
    row rows[5] = {{"geo render (default: 4 samples, EGL)", {0}, 0, 0, 0},
                   {"geo render --samples 0", {0}, 0, 0, 0},
                   {"geo render --backend osmesa", {0}, 0, 0, 0},
                   {"f3d 1.3 (xvfb-run, GLX llvmpipe)", {0}, 0, 0, 0},
                   {"$GEO_BENCH_BASELINE render (default)", {0}, 0, 0, 0}};
    /* An earlier geo build to compare with, measured in the same run. */
    const char *baseline = getenv("GEO_BENCH_BASELINE");
    char *geo_baseline[] = {(char *)baseline, "render", (char *)input, "-o", out, "-q", NULL};
    measure(&rows[0], geo_default);
    measure(&rows[1], geo_nomsaa);
    measure(&rows[2], geo_osmesa);
    if (on_path("f3d") && on_path("xvfb-run"))
        measure(&rows[3], f3d);
    if (baseline)
        measure(&rows[4], geo_baseline);
    double base = rows[0].ok ? bench_median(rows[0].cpu, RUNS) : 0;
    printf("%-36s %10s %10s %10s %10s\n", "program", "median s", "min s", "peak MB", "vs geo");
    for (int i = 0; i < 5; i++) {
        if (i == 4 && !baseline)
            continue;
        if (!rows[i].ok) {
            printf("%-36s %10s\n", rows[i].name, "n/a");
            continue;
        }
        double med = bench_median(rows[i].cpu, RUNS);
        printf("%-36s %10.3f %10.3f %10.1f %9.2fx\n", rows[i].name, med, rows[i].min, rows[i].rss,
               base > 0 ? med / base : 0);
    }
}

#ifdef GEO_BENCH_HAVE_RENDER
static void phases(const char *input)
{
    enum { PHASES = 7 };
    const char *names[PHASES] = {"read",  "context", "renderer (shaders)", "upload (normals, order)",
                                 "draw + finish", "resolve + read back", "PNG encode"};
    double t[PHASES][RUNS];
    char out[PATH_MAX];
    snprintf(out, sizeof out, "%s/bench_render_phases.png", bench_cache_dir());
    for (int run = 0; run < RUNS; run++) {
        double c0 = geo_cpu_seconds();
        geo_mesh *mesh;
        if (geo_mesh_read(input, NULL, &mesh, NULL))
            return;
        double c1 = geo_cpu_seconds();
        geo_render_context *ctx;
        if (geo_render_context_create(GEO_RENDER_BACKEND_AUTO, 512, 512, 4, 0, &ctx)) {
            printf("-- phases: skipped (%s)\n", geo_last_error());
            geo_mesh_destroy(mesh);
            return;
        }
        double c2 = geo_cpu_seconds();
        geo_renderer *r;
        if (geo_renderer_create(geo_render_context_gl(ctx), &r))
            return;
        double c3 = geo_cpu_seconds();
        if (geo_renderer_upload(r, mesh))
            return;
        double c4 = geo_cpu_seconds();
        geo_render_context_bind(ctx);
        geo_render_options o = geo_render_options_default();
        geo_renderer_draw(r, &o, 512, 512);
        geo_render_context_gl(ctx)->Finish();
        double c5 = geo_cpu_seconds();
        geo_image *img;
        if (geo_render_context_read(ctx, &img))
            return;
        double c6 = geo_cpu_seconds();
        geo_image_write(out, img, GEO_IMAGE_PNG);
        double c7 = geo_cpu_seconds();
        geo_image_destroy(img);
        geo_renderer_destroy(r);
        geo_render_context_destroy(ctx);
        geo_mesh_destroy(mesh);
        double c[PHASES + 1] = {c0, c1, c2, c3, c4, c5, c6, c7};
        for (int p = 0; p < PHASES; p++)
            t[p][run] = c[p + 1] - c[p];
    }
    printf("-- in-process phases, CPU-s: the first run (as geo render pays it: fresh memory, driver start-up)\n"
           "   and the median of the %d that follow (memory and driver state reused)\n", RUNS - 1);
    double cold = 0, warm = 0;
    for (int p = 0; p < PHASES; p++) {
        double first = t[p][0], m = bench_median(t[p] + 1, RUNS - 1);
        cold += first;
        warm += m;
        printf("   %-28s %8.3f %8.3f\n", names[p], first, m);
    }
    printf("   %-28s %8.3f %8.3f\n", "sum", cold, warm);
}

/* Frames of a turntable in an 800x600 target with `samples` samples per
 * pixel (4: what a still frame of geo-view costs, 0: a moving one). */
static void frame_loop(const geo_mesh *mesh, const char *label, geo_render_reorder reorder, uint32_t samples)
{
    enum { FRAMES = 12 };
    geo_render_context *ctx;
    if (geo_render_context_create(GEO_RENDER_BACKEND_AUTO, 800, 600, samples, 0, &ctx))
        return;
    geo_renderer *r;
    if (geo_renderer_create(geo_render_context_gl(ctx), &r)) {
        geo_render_context_destroy(ctx);
        return;
    }
    geo_renderer_set_reorder(r, reorder);
    double u0 = geo_cpu_seconds();
    geo_renderer_upload(r, mesh);
    double upload = geo_cpu_seconds() - u0;
    geo_render_context_bind(ctx);
    const geo_gl *gl = geo_render_context_gl(ctx);
    double wall[FRAMES], cpu[FRAMES];
    for (int f = -1; f < FRAMES; f++) { /* frame -1 compiles the shaders */
        geo_render_options o = geo_render_options_default();
        o.spin_degrees = 360.0f * (float)(f + 1) / FRAMES;
        double w0 = geo_wall_seconds(), c0 = geo_cpu_seconds();
        geo_renderer_draw(r, &o, 800, 600);
        gl->Finish();
        if (f >= 0) {
            wall[f] = (geo_wall_seconds() - w0) * 1e3;
            cpu[f] = (geo_cpu_seconds() - c0) * 1e3;
        }
    }
    printf("   %-34s %9.1f %9.1f %9.3f\n", label, bench_median(wall, FRAMES), bench_median(cpu, FRAMES), upload);
    geo_renderer_destroy(r);
    geo_render_context_destroy(ctx);
}

static bool section(const char *name);

static void frames(const char *input)
{
    geo_mesh *mesh;
    if (geo_mesh_read(input, NULL, &mesh, NULL))
        return;
    printf("-- interactive frames, %u triangles, 800x600, 4 samples per pixel (median of 12 turntable frames)\n",
           mesh->face_count);
    printf("   %-34s %9s %9s %9s\n", "index order", "wall ms", "CPU ms", "upload s");
    if (section("order")) {
        frame_loop(mesh, "as read, reorder never", GEO_RENDER_REORDER_NEVER, 4);
        frame_loop(mesh, "as read, reorder always", GEO_RENDER_REORDER_ALWAYS, 4);
    }
    frame_loop(mesh, "as read, reorder auto", GEO_RENDER_REORDER_AUTO, 4);
    /* What geo-view draws while the camera moves: one sample per pixel, and
     * above --reduce-above triangles the simplified mesh it made at load. */
    printf("   moving-frame variants (reorder auto; simplify s = geo_lod_simplify of the full mesh)\n");
    frame_loop(mesh, "full mesh, 1 sample", GEO_RENDER_REORDER_AUTO, 0);
    static const uint64_t reduced[] = {75000, 150000, 250000};
    for (size_t i = 0; section("reduced") && i < sizeof reduced / sizeof reduced[0]; i++) {
        geo_mesh *copy;
        if (geo_mesh_copy(mesh, &copy))
            break;
        geo_lod_options lo = geo_lod_options_default();
        lo.target_triangles = reduced[i];
        double c0 = geo_cpu_seconds();
        geo_status s = geo_lod_simplify(copy, &lo, NULL);
        double simplify = geo_cpu_seconds() - c0;
        if (!s) {
            char label[96];
            snprintf(label, sizeof label, "reduced %uk, 1 sample (%.1f s)", (unsigned)(reduced[i] / 1000), simplify);
            frame_loop(copy, label, GEO_RENDER_REORDER_AUTO, 0);
            snprintf(label, sizeof label, "reduced %uk, 4 samples", (unsigned)(reduced[i] / 1000));
            frame_loop(copy, label, GEO_RENDER_REORDER_AUTO, 4);
        }
        geo_mesh_destroy(copy);
    }
    if (!section("order")) {
        geo_mesh_destroy(mesh);
        return;
    }
    /* Triangles shuffled (a seeded Fisher-Yates): the order a file written
     * without locality has. */
    uint64_t state = 0x9e3779b97f4a7c15ull;
    for (uint32_t i = mesh->face_count - 1; i > 0; i--) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        uint32_t j = (uint32_t)((state >> 33) % (i + 1));
        uint32_t tmp[3];
        memcpy(tmp, mesh->indices + 3 * (size_t)i, sizeof tmp);
        memcpy(mesh->indices + 3 * (size_t)i, mesh->indices + 3 * (size_t)j, sizeof tmp);
        memcpy(mesh->indices + 3 * (size_t)j, tmp, sizeof tmp);
    }
    frame_loop(mesh, "shuffled, reorder never", GEO_RENDER_REORDER_NEVER, 4);
    frame_loop(mesh, "shuffled, reorder auto", GEO_RENDER_REORDER_AUTO, 4);
    geo_mesh_destroy(mesh);
}
#endif

/* geo-view's own loop under Xvfb: a script drags the camera (press, three
 * moves, release) twelve times; geo-view's `timing` command reports the
 * median CPU ms (user+sys of the process, llvmpipe's threads included) and
 * wall ms of the moving frames (on the clustered preview, or on the
 * simplified mesh after the script's `simplified`), the still frames drawn when the drag ends,
 * and the frames that reused a kept still image. Each configuration runs
 * VIEW_RUNS times; the table gives the median of the runs' medians. */
static const char *find_view(void)
{
    static char path[PATH_MAX];
    const char *env = getenv("GEO_BENCH_VIEW");
    if (env)
        return env;
    snprintf(path, sizeof path, "%s", find_geo());
    char *slash = strrchr(path, '/');
    if (!slash)
        return "geo-view";
    *slash = 0;
    slash = strrchr(path, '/');
    if (slash)
        *slash = 0;
    strcat(path, "/viewer/geo-view");
    return path;
}

static void view_loop(const char *input)
{
    enum { VIEW_RUNS = 5, KINDS = 3 };
    const char *view = find_view();
    if (!exists(view) || !on_path("xvfb-run")) {
        printf("-- geo-view loop: skipped (no %s or no xvfb-run)\n", view);
        return;
    }
    /* Two scripts: the same drags on the clustered preview geo-view shows at
     * once, and after `simplified` on the quadric simplification that
     * replaces it. */
    char scripts[2][PATH_MAX];
    for (int k = 0; k < 2; k++) {
        snprintf(scripts[k], sizeof scripts[k], "%s/bench_view%s.txt", bench_cache_dir(), k ? "_simplified" : "");
        FILE *f = fopen(scripts[k], "w");
        if (!f)
            return;
        if (k)
            fprintf(f, "simplified\n");
        /* A first drag compiles both paths' shaders; its frames are not counted. */
        fprintf(f, "view iso\npress 400 300\nmove 410 300\nrelease 410 300\ntiming\n");
        for (int i = 0; i < 12; i++) {
            fprintf(f, "press 400 300\n");
            for (int m = 1; m <= 3; m++)
                fprintf(f, "move %d %d\n", 400 + 15 * m, 300 + 4 * m);
            fprintf(f, "release 445 312\nkey s\nkey s\n"); /* the overlay toggled: the still image is reused */
        }
        fprintf(f, "timing\n");
        fclose(f);
    }
    static const struct {
        const char *label, *args;
        int script;
    } configs[] = {{"defaults (clustered mesh, 4 samples still)", "", 0},
                   {"after `simplified` (QEM mesh moving)", "", 1},
                   {"--reduce-above 1e9 (full mesh moving)", "--reduce-above 1000000000", 0},
                   {"--samples 0 (still frames 1 sample)", "--samples 0", 0}};
    printf("-- geo-view loop under xvfb-run, %s, 800x600: median CPU ms / wall ms per frame (median of %d runs)\n",
           input, VIEW_RUNS);
    printf("   %-42s %15s %15s %15s\n", "geo-view options", "moving cpu/wall", "still cpu/wall", "reused cpu/wall");
    for (size_t c = 0; c < sizeof configs / sizeof configs[0]; c++) {
        double cpu[KINDS][VIEW_RUNS], wall[KINDS][VIEW_RUNS];
        int runs = 0;
        for (int run = 0; run < VIEW_RUNS; run++) {
            char cmd[4 * PATH_MAX];
            snprintf(cmd, sizeof cmd,
                     "xvfb-run -a -s '-screen 0 1024x768x24' '%s' '%s' --size 800x600 --samples 4 %s --script '%s' "
                     "2>/dev/null",
                     view, input, configs[c].args, scripts[configs[c].script]);
            fflush(stdout);
            FILE *p = popen(cmd, "r");
            if (!p)
                break;
            char line[512];
            bool got = false;
            while (fgets(line, sizeof line, p)) {
                unsigned n[KINDS];
                double v[KINDS][2];
                if (sscanf(line, "timing moving %u cpu_ms %lf wall_ms %lf still %u cpu_ms %lf wall_ms %lf reused %u "
                                 "cpu_ms %lf wall_ms %lf",
                           &n[0], &v[0][0], &v[0][1], &n[1], &v[1][0], &v[1][1], &n[2], &v[2][0], &v[2][1]) == 9 &&
                    n[0] >= 12) {
                    for (int k = 0; k < KINDS; k++) {
                        cpu[k][runs] = v[k][0];
                        wall[k][runs] = v[k][1];
                    }
                    got = true;
                }
            }
            if (pclose(p) == 0 && got)
                runs++;
        }
        if (runs == 0) {
            printf("   %-42s %15s\n", configs[c].label, "n/a");
            continue;
        }
        printf("   %-42s", configs[c].label);
        for (int k = 0; k < KINDS; k++)
            printf("   %6.1f %6.1f", bench_median(cpu[k], (size_t)runs), bench_median(wall[k], (size_t)runs));
        printf("\n");
    }
}

static void cache_order(const char *path, const char *label, bool shuffle)
{
    geo_mesh *mesh;
    if (geo_mesh_read(path, NULL, &mesh, NULL))
        return;
    size_t n = 3 * (size_t)mesh->face_count, nv = mesh->vertex_count;
    if (mesh->face_offsets[mesh->face_count] != n) {
        geo_mesh_destroy(mesh);
        return;
    }
    if (shuffle) {
        uint64_t state = 12345;
        for (uint32_t i = mesh->face_count - 1; i > 0; i--) {
            state = state * 6364136223846793005ull + 1442695040888963407ull;
            uint32_t j = (uint32_t)((state >> 33) % (i + 1));
            uint32_t tmp[3];
            memcpy(tmp, mesh->indices + 3 * (size_t)i, sizeof tmp);
            memcpy(mesh->indices + 3 * (size_t)i, mesh->indices + 3 * (size_t)j, sizeof tmp);
            memcpy(mesh->indices + 3 * (size_t)j, tmp, sizeof tmp);
        }
    }
    uint32_t *ours = malloc(n * sizeof *ours), *peer = malloc(n * sizeof *peer);
    double t_ours[RUNS], t_peer[RUNS];
    for (int i = 0; i < RUNS; i++) {
        double c0 = geo_cpu_seconds();
        geo_mesh_optimize_vertex_cache(ours, mesh->indices, n, nv, NULL, NULL);
        t_ours[i] = geo_cpu_seconds() - c0;
#ifdef GEO_BENCH_HAVE_MESHOPT
        c0 = geo_cpu_seconds();
        meshopt_optimizeVertexCache(peer, mesh->indices, n, nv);
        t_peer[i] = geo_cpu_seconds() - c0;
#else
        t_peer[i] = 0;
#endif
    }
    geo_vertex_cache_stats in, a;
    geo_vertex_cache_analyze(mesh->indices, n, nv, 16, &in);
    geo_vertex_cache_analyze(ours, n, nv, 16, &a);
    printf("   %-24s %9zu %7.3f %7.3f %7.3f", label, n / 3, in.acmr, a.acmr, a.atvr);
#ifdef GEO_BENCH_HAVE_MESHOPT
    struct meshopt_VertexCacheStatistics m = meshopt_analyzeVertexCache(peer, n, nv, 16, 0, 0);
    struct meshopt_VertexCacheStatistics mo = meshopt_analyzeVertexCache(ours, n, nv, 16, 0, 0);
    double tp = bench_median(t_peer, RUNS);
    printf(" %7.3f %7.3f %7.3f %6.3f %6.3f %5.2fx", mo.acmr, m.acmr, m.atvr, bench_median(t_ours, RUNS), tp,
           bench_median(t_ours, RUNS) / tp);
#else
    printf("  (meshoptimizer not built in)");
#endif
    printf("\n");
    free(ours);
    free(peer);
    geo_mesh_destroy(mesh);
}

/* GEO_BENCH_SECTIONS: a comma-separated subset of phases, order (vertex
 * cache order, and the frames of other orders), frames, reduced (frames of
 * simplified meshes), view (geo-view's own loop), end (default: all). */
static bool section(const char *name)
{
    const char *list = getenv("GEO_BENCH_SECTIONS");
    if (!list || !*list)
        return true;
    size_t n = strlen(name);
    for (const char *p = list; (p = strstr(p, name)) != NULL; p += n)
        if ((p == list || p[-1] == ',') && (p[n] == 0 || p[n] == ','))
            return true;
    return false;
}

int main(int argc, char **argv)
{
    char input[PATH_MAX];
    if (argc > 1)
        snprintf(input, sizeof input, "%s", argv[1]);
    else if (!make_input(input, sizeof input)) {
        fprintf(stderr, "bench_render: cannot make the input mesh (CGAL data missing?)\n");
        return 1;
    }
#ifdef GEO_BENCH_HAVE_RENDER
    if (section("phases"))
        phases(input); /* first, while the process's memory is still fresh */
#endif
    if (section("order")) {
    printf("-- vertex cache order: FIFO-16 ACMR of the input, libgeo (Forsyth, LRU 32) and meshopt_optimizeVertexCache\n");
    printf("   %-24s %9s %7s %7s %7s %7s %7s %7s %6s %6s %6s\n", "mesh", "tris", "input", "geo", "atvr", "geo/mo",
           "meshopt", "atvr", "geo s", "mo s", "ratio");
    char bunny[PATH_MAX];
    snprintf(bunny, sizeof bunny, "%s/cgal/data/meshes/bunny00.off", bench_cache_dir());
    cache_order(bunny, "bunny00", false);
    cache_order(bunny, "bunny00 shuffled", true);
    cache_order(input, "bunny00 loop 2", false);
    cache_order(input, "bunny00 loop 2 shuffled", true);
    }
#ifdef GEO_BENCH_HAVE_RENDER
    if (section("frames"))
        frames(input);
#endif
    if (section("view"))
        view_loop(input);
    if (section("end"))
        end_to_end(input);
    printf("peak RSS of the bench process itself: %.1f MB\n", bench_peak_rss_mb());
    return 0;
}
