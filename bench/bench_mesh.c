/* bench_mesh: mesh processing on a ~2M-triangle closed sphere.
 * Peer: meshoptimizer's meshopt_generateVertexRemap + remap buffers, which
 * is the exact weld of an unindexed triangle soup. Medians of 5 runs, CPU
 * time (user + sys). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <meshoptimizer.h>

#include "benchutil.h"
#include "geo/mesh.h"

#define RUNS 5

static geo_mesh *sphere(uint32_t rings, uint32_t segments)
{
    geo_mesh *m;
    if (geo_mesh_create(NULL, &m))
        exit(1);
    uint32_t nv = 2 + (rings - 1) * segments, nt = 2 * segments * (rings - 1);
    uint32_t first;
    if (geo_mesh_reserve(m, nv, nt, nt * 3) || geo_mesh_add_vertices(m, nv, &first))
        exit(1);
    float *p = m->positions;
    p[0] = 0, p[1] = 0, p[2] = 1;
    for (uint32_t i = 1; i < rings; i++)
        for (uint32_t j = 0; j < segments; j++) {
            double th = 3.14159265358979 * i / rings, ph = 2 * 3.14159265358979 * j / segments;
            float *q = p + (size_t)(1 + (i - 1) * segments + j) * 3;
            q[0] = (float)(sin(th) * cos(ph)), q[1] = (float)(sin(th) * sin(ph)), q[2] = (float)cos(th);
        }
    float *s = p + (size_t)(nv - 1) * 3;
    s[0] = 0, s[1] = 0, s[2] = -1;
    uint32_t *idx = malloc((size_t)nt * 12), k = 0;
    for (uint32_t j = 0; j < segments; j++) {
        uint32_t j1 = (j + 1) % segments;
        idx[k++] = 0, idx[k++] = 1 + j, idx[k++] = 1 + j1;
    }
    for (uint32_t i = 0; i + 2 < rings; i++)
        for (uint32_t j = 0; j < segments; j++) {
            uint32_t j1 = (j + 1) % segments, a = 1 + i * segments + j, b = 1 + i * segments + j1;
            uint32_t c = a + segments, d = b + segments;
            idx[k++] = a, idx[k++] = c, idx[k++] = d, idx[k++] = a, idx[k++] = d, idx[k++] = b;
        }
    uint32_t last = 1 + (rings - 2) * segments;
    for (uint32_t j = 0; j < segments; j++) {
        uint32_t j1 = (j + 1) % segments;
        idx[k++] = nv - 1, idx[k++] = last + j1, idx[k++] = last + j;
    }
    if (geo_mesh_add_faces(m, idx, nt, 3))
        exit(1);
    free(idx);
    return m;
}

static geo_mesh *soup(const geo_mesh *src)
{
    geo_mesh *m;
    uint32_t ni = src->face_offsets[src->face_count], first;
    if (geo_mesh_create(NULL, &m) || geo_mesh_reserve(m, ni, ni / 3, ni) || geo_mesh_add_vertices(m, ni, &first))
        exit(1);
    uint32_t *idx = malloc((size_t)ni * 4);
    for (uint32_t c = 0; c < ni; c++) {
        memcpy(m->positions + (size_t)c * 3, src->positions + (size_t)src->indices[c] * 3, 12);
        idx[c] = c;
    }
    if (geo_mesh_add_faces(m, idx, ni / 3, 3))
        exit(1);
    free(idx);
    return m;
}

typedef struct timing {
    double cpu[RUNS], wall[RUNS];
} timing;

static void report(const char *name, timing *t, double peer)
{
    double cpu = bench_median(t->cpu, RUNS), wall = bench_median(t->wall, RUNS);
    if (peer > 0)
        printf("%-34s %8.3f %8.3f   %6.2fx\n", name, cpu, wall, cpu / peer);
    else
        printf("%-34s %8.3f %8.3f\n", name, cpu, wall);
}

#define MEASURE(t, r, body)                                                      \
    do {                                                                         \
        double c0_ = geo_cpu_seconds(), w0_ = geo_wall_seconds();                \
        body;                                                                    \
        (t).cpu[r] = geo_cpu_seconds() - c0_;                                    \
        (t).wall[r] = geo_wall_seconds() - w0_;                                  \
    } while (0)

int main(void)
{
    geo_mesh *m = sphere(1000, 1000);
    printf("sphere: %u vertices, %u triangles; medians of %d runs\n", m->vertex_count, m->face_count, RUNS);
    printf("%-34s %8s %8s   %s\n", "operation", "cpu s", "wall s", "vs meshopt");
    timing t_validate, t_weld, t_weld_eps, t_meshopt, t_normals_area, t_normals_angle, t_crease, t_faces,
        t_transform;
    for (int r = 0; r < RUNS; r++) {
        geo_mesh_report rep;
        MEASURE(t_validate, r, geo_mesh_validate(m, &rep));
        if (!rep.closed || rep.euler != 2) {
            fprintf(stderr, "validate: unexpected report\n");
            return 1;
        }

        geo_mesh *s = soup(m);
        uint32_t n = s->vertex_count;
        geo_weld_stats st;
        MEASURE(t_weld, r, geo_mesh_weld(s, NULL, NULL, &st));
        if (st.vertices_after != m->vertex_count)
            return 1;
        geo_mesh_destroy(s);

        s = soup(m);
        geo_weld_options wo = geo_weld_options_default();
        wo.epsilon = 1e-6f;
        MEASURE(t_weld_eps, r, geo_mesh_weld(s, &wo, NULL, &st));
        if (st.vertices_after != m->vertex_count)
            return 1;
        geo_mesh_destroy(s);

        /* meshoptimizer: remap table, then the vertex and index buffers. */
        s = soup(m);
        unsigned int *remap = malloc((size_t)n * 4);
        float *vertices = malloc((size_t)n * 12);
        unsigned int *indices = malloc((size_t)n * 4);
        size_t unique = 0;
        MEASURE(t_meshopt, r, {
            unique = meshopt_generateVertexRemap(remap, NULL, n, s->positions, n, 12);
            meshopt_remapVertexBuffer(vertices, s->positions, n, 12, remap);
            meshopt_remapIndexBuffer(indices, NULL, n, remap);
        });
        if (unique != m->vertex_count)
            return 1;
        free(remap);
        free(vertices);
        free(indices);
        geo_mesh_destroy(s);

        geo_normal_options no = geo_normal_options_default();
        MEASURE(t_normals_area, r, geo_mesh_compute_normals(m, &no));
        no.weight = GEO_NORMAL_WEIGHT_ANGLE;
        MEASURE(t_normals_angle, r, geo_mesh_compute_normals(m, &no));
        no.weight = GEO_NORMAL_WEIGHT_AREA;
        no.crease_angle_degrees = 30;
        MEASURE(t_crease, r, geo_mesh_compute_normals(m, &no));
        float *fn = malloc((size_t)m->face_count * 12);
        MEASURE(t_faces, r, geo_mesh_face_normals(m, fn));
        free(fn);
        float scale[16] = {2, 0, 0, 0, 0, 3, 0, 0, 0, 0, 0.5f, 0, 1, 2, 3, 1};
        MEASURE(t_transform, r, geo_mesh_transform(m, scale));
        float undo[16] = {0.5f, 0, 0, 0, 0, 1.0f / 3, 0, 0, 0, 0, 2, 0, -0.5f, -2.0f / 3, -6, 1};
        geo_mesh_transform(m, undo);
    }
    double peer = bench_median(t_meshopt.cpu, RUNS);
    report("validate", &t_validate, 0);
    report("weld exact (soup, 6M vertices)", &t_weld, peer);
    report("weld epsilon 1e-6 (soup)", &t_weld_eps, peer);
    report("meshoptimizer remap+buffers", &t_meshopt, peer);
    report("normals area", &t_normals_area, 0);
    report("normals angle", &t_normals_angle, 0);
    report("normals area, crease 30", &t_crease, 0);
    report("face normals", &t_faces, 0);
    report("transform", &t_transform, 0);
    printf("peak RSS %.0f MB\n", bench_peak_rss_mb());
    geo_mesh_destroy(m);
    return 0;
}
