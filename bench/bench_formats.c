/* OFF / PLY / STL reading and writing: libgeo against assimp (Debian
 * libassimp-dev) on the same files, in one run. Input: a grid of
 * ~1M triangles with normals and texture coordinates, written once per
 * encoding into the cache dir. Times are medians of CPU (user+sys) seconds. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "benchutil.h"
#include "geo/io.h"

#define GRID 700
#define RUNS 5

static geo_mesh *make_grid(void)
{
    geo_mesh *m;
    if (geo_mesh_create(NULL, &m) || geo_mesh_enable_attributes(m, GEO_ATTR_NORMAL | GEO_ATTR_UV) ||
        geo_mesh_add_vertices(m, (GRID + 1) * (GRID + 1), NULL))
        return NULL;
    for (uint32_t j = 0; j <= GRID; j++)
        for (uint32_t i = 0; i <= GRID; i++) {
            size_t v = (size_t)j * (GRID + 1) + i;
            m->positions[v * 3] = (float)i / 3.0f + 0.1234567f;
            m->positions[v * 3 + 1] = (float)j * 0.00123f;
            m->positions[v * 3 + 2] = (float)((i * 7 + j * 13) % 101) / 97.0f;
            m->normals[v * 3 + 2] = 1.0f;
            m->uvs[v * 2] = (float)i / GRID;
            m->uvs[v * 2 + 1] = (float)j / GRID;
        }
    for (uint32_t j = 0; j < GRID; j++)
        for (uint32_t i = 0; i < GRID; i++) {
            uint32_t a = j * (GRID + 1) + i, b = a + 1, c = a + GRID + 1, d = c + 1;
            uint32_t tri[6] = {a, b, d, a, d, c};
            if (geo_mesh_add_faces(m, tri, 2, 3))
                return NULL;
        }
    return m;
}

int main(void)
{
    static const struct {
        const char *file;
        bool binary;
    } files[] = {{"grid_le.ply", true}, {"grid.stl", true}, {"grid_ascii.ply", false}, {"grid.off", false},
                 {"grid_ascii.stl", false}};
    geo_mesh *m = make_grid();
    if (!m) {
        fprintf(stderr, "bench_formats: %s\n", geo_last_error());
        return 1;
    }
    printf("%-16s %8s | %-24s | %-34s | %s\n", "file", "MB", "libgeo write", "libgeo read", "assimp read / +join");
    for (size_t f = 0; f < sizeof files / sizeof files[0]; f++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", bench_cache_dir(), files[f].file);
        geo_write_options wo = geo_write_options_default();
        wo.binary = files[f].binary;
        double write[RUNS], read[RUNS], peer[RUNS], peer_join[RUNS];
        int runs = files[f].binary ? RUNS : 3;
        uint32_t vertices = 0, faces = 0, peer_vertices = 0;
        for (int r = 0; r < runs; r++) {
            double t = geo_cpu_seconds();
            if (geo_mesh_write(path, m, &wo)) {
                fprintf(stderr, "bench_formats: %s\n", geo_last_error());
                return 1;
            }
            write[r] = geo_cpu_seconds() - t;
            t = geo_cpu_seconds();
            geo_mesh *back;
            if (geo_mesh_read(path, NULL, &back, NULL)) {
                fprintf(stderr, "bench_formats: %s\n", geo_last_error());
                return 1;
            }
            read[r] = geo_cpu_seconds() - t;
            vertices = back->vertex_count;
            faces = back->face_count;
            geo_mesh_destroy(back);
            t = geo_cpu_seconds();
            const struct aiScene *s = aiImportFile(path, 0);
            peer[r] = geo_cpu_seconds() - t;
            aiReleaseImport(s);
            t = geo_cpu_seconds();
            s = aiImportFile(path, aiProcess_JoinIdenticalVertices);
            peer_join[r] = geo_cpu_seconds() - t;
            peer_vertices = s && s->mNumMeshes ? s->mMeshes[0]->mNumVertices : 0;
            aiReleaseImport(s);
        }
        struct stat st;
        stat(path, &st);
        double mb = (double)st.st_size / 1e6;
        double w = bench_median(write, (size_t)runs), rd = bench_median(read, (size_t)runs);
        double p = bench_median(peer, (size_t)runs), pj = bench_median(peer_join, (size_t)runs);
        printf("%-16s %8.1f | %6.3f s %6.0f MB/s     | %6.3f s %6.0f MB/s %7uv %7uf | %6.3f s (%4.1fx) / %6.3f s "
               "(%4.1fx) %7uv\n",
               files[f].file, mb, w, mb / w, rd, mb / rd, vertices, faces, p, p / rd, pj, pj / rd, peer_vertices);
    }
    printf("CPU seconds, medians of %d runs (3 for text); (Nx) = assimp time / libgeo time; peak RSS %.0f MB\n", RUNS,
           bench_peak_rss_mb());
    geo_mesh_destroy(m);
    return 0;
}
