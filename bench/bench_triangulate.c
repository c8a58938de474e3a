/* Triangulating all 59 earcut fixtures (real polygons with holes) in one
 * run: libgeo's ear clipping against the GLU tessellator (Mesa's libGLU,
 * odd winding rule, no GL context needed) and CGAL's constrained Delaunay
 * triangulation through libgeo's shim. CPU time (user + sys), medians of
 * several runs of the whole set, every peer measured in the same process
 * and in the same runs (GEO_BENCH_VERBOSE=1 adds per-fixture times). */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "benchutil.h"
#include "geo/polygon.h"

#ifdef GEO_BENCH_HAVE_GLU
#include <GL/glu.h>
#endif

#define RUNS 9
#define MAX_FIXTURES 128

typedef struct fixture {
    char name[64];
    double *xy;
    uint32_t *offsets;
    uint32_t rings;
} fixture;

static int compare_names(const void *a, const void *b)
{
    return strcmp(((const fixture *)a)->name, ((const fixture *)b)->name);
}

static int load(const char *dir, fixture *out)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) && n < MAX_FIXTURES) {
        size_t len = strlen(e->d_name);
        if (len < 6 || strcmp(e->d_name + len - 5, ".json") != 0)
            continue;
        char path[8192];
        snprintf(path, sizeof path, "%.4000s/%.4000s", dir, e->d_name);
        FILE *f = fopen(path, "rb");
        if (!f)
            continue;
        fseek(f, 0, SEEK_END);
        long size = ftell(f);
        fseek(f, 0, SEEK_SET);
        char *text = malloc((size_t)size + 1);
        if (text && fread(text, 1, (size_t)size, f) == (size_t)size) {
            fixture *fx = &out[n];
            snprintf(fx->name, sizeof fx->name, "%.*s", (int)(len - 5), e->d_name);
            if (geo_polygon2d_parse_json(text, (size_t)size, path, &fx->xy, &fx->offsets, &fx->rings) == GEO_OK)
                n++;
        }
        free(text);
        fclose(f);
    }
    closedir(d);
    qsort(out, (size_t)n, sizeof *out, compare_names);
    return n;
}

/* One pass over every fixture; returns the triangle total, or -1 on failure. */
static long run_libgeo(const fixture *fx, int n, geo_triangulate_method method)
{
    long total = 0;
    geo_triangulate_options o = {.method = method};
    for (int i = 0; i < n; i++) {
        geo_polygon2d p = {fx[i].xy, fx[i].offsets, fx[i].rings};
        geo_triangulation t;
        if (geo_polygon2d_triangulate(&p, &o, &t, NULL) != GEO_OK)
            return -1;
        total += t.triangle_count;
        geo_triangulation_free(&t);
    }
    return total;
}

#ifdef GEO_BENCH_HAVE_GLU
typedef struct glu_state {
    long triangles;
    long corners;
    double *combined; /* storage for vertices GLU creates at intersections */
    size_t combined_count, combined_cap;
} glu_state;

static void glu_begin(GLenum type, void *user)
{
    (void)type;
    (void)user;
}
static void glu_vertex(void *vertex, void *user)
{
    (void)vertex;
    glu_state *s = user;
    if (++s->corners % 3 == 0)
        s->triangles++;
}
static void glu_end(void *user)
{
    (void)user;
}
static void glu_edge_flag(GLboolean flag, void *user)
{
    /* registering it makes GLU emit independent triangles only */
    (void)flag;
    (void)user;
}
static void glu_combine(GLdouble coords[3], void *data[4], GLfloat weight[4], void **out, void *user)
{
    (void)data;
    (void)weight;
    glu_state *s = user;
    if (s->combined_count == s->combined_cap) {
        *out = NULL;
        return;
    }
    double *v = s->combined + 3 * s->combined_count++;
    v[0] = coords[0];
    v[1] = coords[1];
    v[2] = coords[2];
    *out = v;
}
static void glu_error(GLenum error, void *user)
{
    (void)error;
    (void)user;
}

static long run_glu(const fixture *fx, int n, double **xyz)
{
    GLUtesselator *tess = gluNewTess();
    if (!tess)
        return -1;
    typedef void (*glu_callback)(void);
    gluTessCallback(tess, GLU_TESS_BEGIN_DATA, (glu_callback)glu_begin);
    gluTessCallback(tess, GLU_TESS_VERTEX_DATA, (glu_callback)glu_vertex);
    gluTessCallback(tess, GLU_TESS_END_DATA, (glu_callback)glu_end);
    gluTessCallback(tess, GLU_TESS_EDGE_FLAG_DATA, (glu_callback)glu_edge_flag);
    gluTessCallback(tess, GLU_TESS_COMBINE_DATA, (glu_callback)glu_combine);
    gluTessCallback(tess, GLU_TESS_ERROR_DATA, (glu_callback)glu_error);
    gluTessProperty(tess, GLU_TESS_WINDING_RULE, GLU_TESS_WINDING_ODD);
    gluTessNormal(tess, 0, 0, 1);
    static double combined[3 * 65536];
    glu_state s = {0, 0, combined, 0, 65536};
    for (int i = 0; i < n; i++) {
        gluTessBeginPolygon(tess, &s);
        for (uint32_t r = 0; r < fx[i].rings; r++) {
            gluTessBeginContour(tess);
            for (uint32_t k = fx[i].offsets[r]; k < fx[i].offsets[r + 1]; k++)
                gluTessVertex(tess, xyz[i] + 3 * k, xyz[i] + 3 * k);
            gluTessEndContour(tess);
        }
        gluTessEndPolygon(tess);
        s.combined_count = 0;
    }
    gluDeleteTess(tess);
    return s.triangles;
}
#endif


int main(void)
{
    const char *root = getenv("GEO_SHARED_DATA");
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/polygons/fixtures", root ? root : "../shared/data");
    static fixture fx[MAX_FIXTURES];
    int n = load(dir, fx);
    if (n == 0) {
        printf("skip: no fixtures in %s (set GEO_SHARED_DATA)\n", dir);
        return 0;
    }
    long points = 0;
    for (int i = 0; i < n; i++)
        points += fx[i].offsets[fx[i].rings];
    printf("%d earcut fixtures, %ld points; CPU ms for the whole set, medians of %d runs\n", n, points, RUNS);
    printf("%-28s %10s %10s %12s\n", "method", "cpu ms", "triangles", "vs libgeo ear");
    if (getenv("GEO_BENCH_VERBOSE")) {
        /* per-fixture times, to see where the time goes */
        for (int i = 0; i < n; i++) {
            double t[RUNS];
            for (int r = 0; r < RUNS; r++) {
                double c0 = geo_cpu_seconds();
                run_libgeo(fx + i, 1, GEO_TRIANGULATE_EAR);
                t[r] = geo_cpu_seconds() - c0;
            }
            printf("  %-24s %8u points %8.3f ms\n", fx[i].name, fx[i].offsets[fx[i].rings], bench_median(t, RUNS) * 1e3);
        }
    }
    /* the methods take turns within each run, so that a change in the
     * machine's load shifts them all alike and the ratios hold */
#ifdef GEO_BENCH_HAVE_GLU
    double *xyz[MAX_FIXTURES];
    for (int i = 0; i < n; i++) {
        uint32_t m = fx[i].offsets[fx[i].rings];
        xyz[i] = malloc(((size_t)m + 1) * 3 * sizeof(double));
        for (uint32_t k = 0; k < m; k++) {
            xyz[i][3 * k] = fx[i].xy[2 * k];
            xyz[i][3 * k + 1] = fx[i].xy[2 * k + 1];
            xyz[i][3 * k + 2] = 0;
        }
    }
    run_glu(fx, n, xyz);
    long glu_tris = 0;
    double glu_t[RUNS];
#endif
    bool have_cdt = run_libgeo(fx, n, GEO_TRIANGULATE_CDT) >= 0;
    run_libgeo(fx, n, GEO_TRIANGULATE_EAR); /* warm-up */
    long ear_tris = 0, cdt_tris = 0;
    double ear_t[RUNS], cdt_t[RUNS];
    for (int r = 0; r < RUNS; r++) {
        double c0 = geo_cpu_seconds();
        ear_tris = run_libgeo(fx, n, GEO_TRIANGULATE_EAR);
        double c1 = geo_cpu_seconds();
        ear_t[r] = c1 - c0;
        if (have_cdt) {
            cdt_tris = run_libgeo(fx, n, GEO_TRIANGULATE_CDT);
            cdt_t[r] = geo_cpu_seconds() - c1;
        }
#ifdef GEO_BENCH_HAVE_GLU
        double c2 = geo_cpu_seconds();
        glu_tris = run_glu(fx, n, xyz);
        glu_t[r] = geo_cpu_seconds() - c2;
#endif
    }
    double ear = bench_median(ear_t, RUNS);
    printf("%-28s %10.2f %10ld %12s\n", "libgeo ear clipping", ear * 1e3, ear_tris, "1.00x");
    if (have_cdt) {
        double cdt = bench_median(cdt_t, RUNS);
        printf("%-28s %10.2f %10ld %11.2fx\n", "CGAL CDT (libgeo shim)", cdt * 1e3, cdt_tris, cdt / ear);
    } else {
        printf("%-28s %10s\n", "CGAL CDT (libgeo shim)", "n/a (built without CGAL)");
    }
#ifdef GEO_BENCH_HAVE_GLU
    double glu = bench_median(glu_t, RUNS);
    printf("%-28s %10.2f %10ld %11.2fx\n", "GLU tessellator (odd rule)", glu * 1e3, glu_tris, glu / ear);
    printf("goal: <= 30 ms and >= 3x faster than GLU: %.2f ms, %.2fx (%s)\n", ear * 1e3, glu / ear,
           ear <= 0.030 && glu / ear >= 3 ? "met" : "not met");
    for (int i = 0; i < n; i++)
        free(xyz[i]);
#else
    printf("%-28s %10s\n", "GLU tessellator", "n/a (libGLU not found)");
#endif
    for (int i = 0; i < n; i++) {
        free(fx[i].xy);
        free(fx[i].offsets);
    }
    return 0;
}
