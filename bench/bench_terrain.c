/* Terrain and noise: libgeo against stb_perlin (Debian libstb-dev) on a
 * 4096 x 4096 float map, single thread: Perlin 2D fill, fBm with 6 octaves;
 * then libgeo's FFT synthesis (FFTW_ESTIMATE planning included) and
 * diamond-square on 4097^2. CPU time (user + sys), median of several runs,
 * into a map that is already paged in (the first, page-faulting run is
 * reported separately). Both noise libraries sample the same coordinates:
 * 16 lattice cells across the map (256 samples per cell), lacunarity 2,
 * gain 0.5. A second table gives the threads column: the noise methods
 * through geo_terrain_generate with 1 thread and with every core (wall and
 * CPU medians; each run makes a fresh map, so both pay its page faults),
 * and diamond-square the same way. */
#define _POSIX_C_SOURCE 200809L /* sysconf */
#define STB_PERLIN_IMPLEMENTATION
#include <stb/stb_perlin.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "benchutil.h"
#include "geo/noise.h"
#include "geo/terrain.h"

enum { N = 4096 };
static const float FREQ = 16.0f / (float)N;

static long bench_cores(void)
{
    return sysconf(_SC_NPROCESSORS_ONLN);
}

static double median_of(double *v, int n)
{
    return bench_median(v, (size_t)n);
}

static void stb_fill(float *out, int fbm)
{
    for (int y = 0; y < N; y++) {
        float fy = (float)y * FREQ;
        float *row = out + (size_t)y * N;
        for (int x = 0; x < N; x++)
            row[x] = fbm ? stb_perlin_fbm_noise3((float)x * FREQ, fy, 0.0f, 2.0f, 0.5f, 6)
                         : stb_perlin_noise3((float)x * FREQ, fy, 0.0f, 0, 0, 0);
    }
}

/* One geo_terrain_generate of a 4096^2 map (diamond-square: 4097^2); wall and CPU ms. */
static int generate_once(geo_terrain_method method, uint16_t threads, double *wall_ms, double *cpu_ms, double *sink)
{
    geo_terrain_options o = geo_terrain_options_default();
    o.method = method;
    o.size = N;
    o.frequency = 16.0f;
    o.seed = 1;
    o.threads = threads;
    o.memory_limit = (uint64_t)1 << 30;
    geo_heightfield *f;
    double w0 = geo_wall_seconds(), c0 = geo_cpu_seconds();
    if (geo_terrain_generate(&o, &f, NULL)) {
        fprintf(stderr, "bench_terrain: %s\n", geo_last_error());
        return 1;
    }
    *wall_ms = (geo_wall_seconds() - w0) * 1e3;
    *cpu_ms = (geo_cpu_seconds() - c0) * 1e3;
    *sink += f->data[(size_t)N * N / 2];
    geo_heightfield_destroy(f);
    return 0;
}

static double checksum(const float *v, size_t n)
{
    double s = 0.0;
    for (size_t i = 0; i < n; i += 97)
        s += v[i];
    return s;
}

int main(int argc, char **argv)
{
    int runs = argc > 1 ? atoi(argv[1]) : 5;
    if (runs < 1)
        runs = 1;
    if (runs > 16)
        runs = 16; /* the arrays below */
    double t[16], c0, sink = 0.0;
    geo_heightfield *map;
    double before = geo_cpu_seconds();
    if (geo_heightfield_create(NULL, N, N, 0, &map)) {
        fprintf(stderr, "bench_terrain: %s\n", geo_last_error());
        return 1;
    }
    geo_fbm_options perlin = geo_fbm_options_default(), fbm = geo_fbm_options_default();
    perlin.octaves = 1;
    fbm.octaves = 6;
    /* The first run pays the page faults of the fresh 64 MiB map. */
    c0 = geo_cpu_seconds();
    geo_terrain_noise(map, &perlin, 16.0f, false, 1);
    double first = geo_cpu_seconds() - c0 + (c0 - before);
    sink += checksum(map->data, (size_t)N * N);

    printf("%-34s %12s %12s %10s\n", "4096^2 float map, 1 thread", "libgeo ms", "stb_perlin ms", "ratio");
    for (int i = 0; i < runs; i++) {
        c0 = geo_cpu_seconds();
        geo_terrain_noise(map, &perlin, 16.0f, false, 1);
        t[i] = (geo_cpu_seconds() - c0) * 1e3;
    }
    sink += checksum(map->data, (size_t)N * N);
    double geo_perlin = median_of(t, runs);
    int stb_runs = runs < 3 ? runs : 3;
    for (int i = 0; i < stb_runs; i++) {
        c0 = geo_cpu_seconds();
        stb_fill(map->data, 0);
        t[i] = (geo_cpu_seconds() - c0) * 1e3;
    }
    sink += checksum(map->data, (size_t)N * N);
    double stb_perlin = median_of(t, stb_runs);
    printf("%-34s %12.1f %12.1f %9.1fx\n", "Perlin 2D fill", geo_perlin, stb_perlin, stb_perlin / geo_perlin);

    for (int i = 0; i < runs; i++) {
        c0 = geo_cpu_seconds();
        geo_terrain_noise(map, &fbm, 16.0f, false, 1);
        t[i] = (geo_cpu_seconds() - c0) * 1e3;
    }
    sink += checksum(map->data, (size_t)N * N);
    double geo_fbm = median_of(t, runs);
    int stb_fbm_runs = runs < 2 ? runs : 2;
    for (int i = 0; i < stb_fbm_runs; i++) {
        c0 = geo_cpu_seconds();
        stb_fill(map->data, 1);
        t[i] = (geo_cpu_seconds() - c0) * 1e3;
    }
    sink += checksum(map->data, (size_t)N * N);
    double stb_fbm = median_of(t, stb_fbm_runs);
    printf("%-34s %12.1f %12.1f %9.1fx\n", "fBm, 6 octaves", geo_fbm, stb_fbm, stb_fbm / geo_fbm);

    for (int i = 0; i < runs; i++) {
        c0 = geo_cpu_seconds();
        if (geo_terrain_fft(map, 2.0f, 1)) {
            fprintf(stderr, "bench_terrain: %s\n", geo_last_error());
            return 1;
        }
        t[i] = (geo_cpu_seconds() - c0) * 1e3;
    }
    sink += checksum(map->data, (size_t)N * N);
    printf("%-34s %12.1f %12s\n", "FFT 1/f^2 synthesis (ESTIMATE plan)", median_of(t, runs), "-");
    geo_heightfield_destroy(map);

    geo_heightfield *ds;
    c0 = geo_cpu_seconds();
    if (geo_heightfield_create(NULL, N + 1, N + 1, 0, &ds)) {
        fprintf(stderr, "bench_terrain: %s\n", geo_last_error());
        return 1;
    }
    geo_terrain_diamond_square(ds, 4.0f, false, 1);
    double ds_first = (geo_cpu_seconds() - c0) * 1e3;
    for (int i = 0; i < runs; i++) {
        c0 = geo_cpu_seconds();
        geo_terrain_diamond_square(ds, 4.0f, false, 1 + i);
        t[i] = (geo_cpu_seconds() - c0) * 1e3;
    }
    sink += checksum(ds->data, (size_t)(N + 1) * (N + 1));
    printf("%-34s %12.1f %12s\n", "diamond-square 4097^2", median_of(t, runs), "-");
    geo_heightfield_destroy(ds);
    /* The threads column: 1 thread and every core, in the same run. */
    static const geo_terrain_method methods[] = {GEO_TERRAIN_PERLIN, GEO_TERRAIN_FBM, GEO_TERRAIN_DIAMOND_SQUARE};
    static const char *const method_rows[] = {"Perlin 2D, generate", "fBm 6 octaves, generate",
                                              "diamond-square 4097^2, generate"};
    printf("\n%-34s %10s %10s %10s %10s %8s\n", "4096^2 noise map, threads", "1: wall", "1: CPU", "all: wall",
           "all: CPU", "speedup");
    for (size_t m = 0; m < sizeof methods / sizeof *methods; m++) {
        double wall[2], cpu[2], tw[16], tc[16];
        for (int k = 0; k < 2; k++) {
            for (int i = 0; i < runs; i++)
                if (generate_once(methods[m], k ? 0 : 1, &tw[i], &tc[i], &sink))
                    return 1;
            wall[k] = median_of(tw, runs);
            cpu[k] = median_of(tc, runs);
        }
        printf("%-34s %10.1f %10.1f %10.1f %10.1f %7.2fx\n", method_rows[m], wall[0], cpu[0], wall[1], cpu[1],
               wall[0] / wall[1]);
    }
    printf("every core = %u threads here; ms, medians of %d runs\n", (unsigned)bench_cores(), runs);
    printf("first fill of a fresh map (page faults included): Perlin %.1f ms, diamond-square %.1f ms\n",
           first * 1e3, ds_first);
    printf("peak RSS %.1f MiB (one 64 MiB map at a time; FFT runs in place)  [checksum %.3g]\n",
           bench_peak_rss_mb(), sink);
    return 0;
}
