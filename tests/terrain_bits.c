/* Determinism across optimisation levels: this program runs the seeded
 * generators of noise.c and terrain.c and writes every result's bits to
 * the file named by its one argument, with a line per result on stdout
 * ("NAME BYTES FNV-1A"). ctest builds it twice, against the library (built
 * at the configuration's level, -O3 in Release) and against a copy of
 * noise.c and terrain.c compiled at -O0, and compares the two files byte
 * for byte (tests/terrain_o0.sh): any difference fails the test, and the
 * lines say which generator it came from. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/noise.h"
#include "geo/terrain.h"

typedef struct bits {
    FILE *file;
    int failed;
} bits;

static void put(bits *b, const char *name, const void *data, size_t size)
{
    const unsigned char *p = data;
    unsigned long long h = 0xCBF29CE484222325ull;
    for (size_t i = 0; i < size; i++)
        h = (h ^ p[i]) * 0x100000001B3ull;
    printf("%s %zu %016llx\n", name, size, h);
    if (fwrite(data, 1, size, b->file) != size)
        b->failed = 1;
}

static void check(bits *b, geo_status s, const char *what)
{
    if (s) {
        fprintf(stderr, "terrain_bits: %s: %s\n", what, geo_last_error());
        b->failed = 1;
    }
}

static void put_field(bits *b, const char *name, const geo_heightfield *f)
{
    put(b, name, f->data, (size_t)f->width * f->height * sizeof *f->data);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: terrain_bits OUTPUT\n");
        return 2;
    }
    bits b = {fopen(argv[1], "wb"), 0};
    if (!b.file) {
        perror(argv[1]);
        return 1;
    }
    static float row[777], scratch[777];
    geo_perlin2_row(-3.1f, 0.173f, 2.9f, 777, 0, 0, 5, row);
    put(&b, "perlin2_row", row, sizeof row);
    for (int kind = 0; kind < 3; kind++) {
        geo_fbm_options o = geo_fbm_options_default();
        o.kind = (geo_fbm_kind)kind;
        o.octaves = 7;
        check(&b, geo_fbm2_row(0.25f, 0.011f, 1.5f, 777, &o, 9, row, scratch), "fbm2_row");
        put(&b, "fbm2_row", row, sizeof row);
    }
    static float points[3][500];
    for (int i = 0; i < 500; i++) {
        float x = (float)i * 0.0731f - 9.0f, y = (float)i * 0.0377f, z = (float)i * 0.011f;
        points[0][i] = geo_perlin3(x, y, z, 3);
        points[1][i] = geo_simplex2(x, y, 3);
        points[2][i] = geo_simplex3(x, y, z, 3);
    }
    put(&b, "perlin3", points[0], sizeof points[0]);
    put(&b, "simplex2", points[1], sizeof points[1]);
    put(&b, "simplex3", points[2], sizeof points[2]);

    geo_heightfield *f;
    check(&b, geo_heightfield_create(NULL, 257, 257, 0, &f), "heightfield");
    if (f) {
        for (int wrap = 0; wrap < 2; wrap++) {
            check(&b, geo_terrain_diamond_square(f, 3.6f, wrap, 77), "diamond-square");
            put_field(&b, wrap ? "diamond-square-wrap" : "diamond-square", f);
        }
        geo_thermal_options th = {20, 0.01f, 0.5f};
        check(&b, geo_terrain_erode_thermal(f, &th), "thermal erosion");
        put_field(&b, "thermal-erosion", f);
        geo_hydraulic_options hy;
        memset(&hy, 0, sizeof hy);
        hy.droplets = 3000;
        hy.seed = 4;
        check(&b, geo_terrain_erode_hydraulic(f, &hy), "hydraulic erosion");
        put_field(&b, "hydraulic-erosion", f);
        geo_heightfield_destroy(f);
    }
    float profile[257];
    check(&b, geo_terrain_midpoint_1d(profile, 257, 0.6f, 8), "midpoint 1d");
    put(&b, "midpoint-1d", profile, sizeof profile);

    f = NULL;
    check(&b, geo_heightfield_create(NULL, 256, 256, 0, &f), "heightfield");
    if (f) {
        check(&b, geo_terrain_square_square(f, 3.4f, 12), "square-square");
        put_field(&b, "square-square", f);
        geo_fbm_options o = geo_fbm_options_default();
        check(&b, geo_terrain_noise(f, &o, 4, true, 3), "fbm terrain");
        put_field(&b, "fbm-terrain", f);
#if defined(GEO_HAVE_FFTW)
        for (int k = 0; k < 2; k++) {
            float beta = k ? 2.3f : 2.0f; /* the sqrt-only path and the series pow */
            check(&b, geo_terrain_fft(f, beta, 21), "fft");
            put_field(&b, k ? "fft-2.3" : "fft-2.0", f);
        }
#endif
        geo_heightfield_destroy(f);
    }
    if (fclose(b.file))
        b.failed = 1;
    return b.failed;
}
