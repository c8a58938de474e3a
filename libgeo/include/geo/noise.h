/* Gradient noise: Perlin's improved noise, simplex noise and their fractal
 * sums (book §9.6).
 *
 * Every function is a pure function of its arguments and a 32-bit seed: no
 * tables, no global state, so it is reentrant and the same call gives the same
 * bits on any x86-64 at any optimisation level (the sources are compiled with
 * -ffp-contract=off and use only +, -, *, / and comparisons).
 *
 * Lattice: the integer lattice is hashed directly from (cell, seed), so the
 * noise does not repeat every 256 cells as table-based Perlin noise does.
 * Keep coordinates below about 2^16 in magnitude: beyond that a float's
 * fractional part is too coarse for smooth output (still finite and in range).
 *
 * Exact output ranges (the bounds are reached, and results are clamped to
 * them so rounding can never leave them):
 *   geo_perlin2            [-1, 1]   (4 diagonal gradients (±1, ±1); the maximum
 *                                     is reached at a cell centre whose four
 *                                     gradients all point at it)
 *   geo_perlin3            [-1, 1]   (Perlin's 12 edge gradients, scaled by
 *                                     GEO_PERLIN3_SCALE so the reachable maximum is 1)
 *   geo_simplex2/3         [-1, 1]   (scaled by the maximum of the kernel sum)
 *   GEO_FBM_SUM            [-1, 1]   (octaves divided by the sum of their amplitudes)
 *   GEO_FBM_TURBULENCE     [0, 1]    (sum of |noise|, normalised the same way)
 *   GEO_FBM_RIDGED         [0, 1]    (sum of (1 - |noise|)^2, normalised)
 */
#ifndef GEO_NOISE_H
#define GEO_NOISE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "geo/core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Improved Perlin noise (quintic fade 6t^5 - 15t^4 + 10t^3); 0 on the integer lattice. */
float geo_perlin2(float x, float y, uint32_t seed);
float geo_perlin3(float x, float y, float z, uint32_t seed);
/* Periodic (tileable) variants: the lattice wraps every period_x / period_y
 * cells (>= 1), so noise(x + period_x, y) == noise(x, y) bit for bit when the
 * coordinates are exact. Period 0 means "no wrap" on that axis. */
float geo_perlin2_periodic(float x, float y, uint32_t period_x, uint32_t period_y, uint32_t seed);

/* Simplex noise (Perlin 2001, in Gustavsson's formulation), 2D and 3D. */
float geo_simplex2(float x, float y, uint32_t seed);
float geo_simplex3(float x, float y, float z, uint32_t seed);

/* Fills out[i] = geo_perlin2_periodic(x0 + i * dx, y, period_x, 0, seed) for
 * i < count, bit-identical to the point function but vectorised (SSE2). */
void geo_perlin2_row(float x0, float dx, float y, uint32_t count, uint32_t period_x,
                     uint32_t period_y, uint32_t seed, float *out);

typedef enum geo_noise_basis {
    GEO_NOISE_PERLIN = 0,
    GEO_NOISE_SIMPLEX = 1
} geo_noise_basis;

typedef enum geo_fbm_kind {
    GEO_FBM_SUM = 0,        /* fractional Brownian motion: sum of amplitude * noise */
    GEO_FBM_RIDGED = 1,     /* sum of amplitude * (1 - |noise|)^2: sharp ridges */
    GEO_FBM_TURBULENCE = 2  /* sum of amplitude * |noise|: billows */
} geo_fbm_kind;

/* Zero means the default for every field. */
typedef struct geo_fbm_options {
    geo_fbm_kind kind;
    geo_noise_basis basis;  /* simplex has no periodic variant: tiling needs Perlin */
    uint32_t octaves;       /* default 6, at most 24 */
    float lacunarity;       /* frequency ratio between octaves, default 2 */
    float gain;             /* amplitude ratio between octaves, default 0.5 */
    /* Octave k is sampled at (x, y) * lacunarity^k + offset_k, with offset_k a
     * seeded sub-cell offset, so octaves' lattices never coincide and the sum
     * is not pinned to zero on the coarse lattice. */
    bool no_octave_offsets; /* plain textbook sum (pinned to 0 at integer points) */
    /* Periodic sum: the base octave wraps every `period` cells, octave k every
     * period * lacunarity^k; needs an integer lacunarity and the Perlin basis. */
    uint32_t period;
} geo_fbm_options;
geo_fbm_options geo_fbm_options_default(void);

/* Resolves zeros to defaults and checks ranges (octaves 1..24, lacunarity
 * in [1, 16], gain in (0, 1], integer lacunarity when periodic). */
geo_status geo_fbm_options_resolve(const geo_fbm_options *options, geo_fbm_options *out);

/* One fractal-sum sample; `options` NULL means the defaults. Options must be
 * valid (see geo_fbm_options_resolve); invalid ones give 0. */
float geo_fbm2(float x, float y, const geo_fbm_options *options, uint32_t seed);

/* Fills a row with the fractal sum at (x0 + i * dx, y), i < count. Octave k
 * steps along the row in its own coordinates ((x0 * f_k + offset_k) + i * (dx * f_k)),
 * so out[0] == geo_fbm2(x0, y) exactly and the other samples agree with
 * geo_fbm2 to rounding. `scratch` holds `count` floats. */
geo_status geo_fbm2_row(float x0, float dx, float y, uint32_t count, const geo_fbm_options *options,
                        uint32_t seed, float *out, float *scratch);

/* Fills a width x height grid, out[j * stride + i] = the fractal sum at
 * (x0 + i * dx, y0 + j * dy): each row is bit for bit the row that
 * geo_fbm2_row gives for y = y0 + (float)j * dy, but as the rows share
 * their x coordinates, the per-sample lattice positions and fades are
 * computed once per octave for all rows (heightmaps use this). Allocates
 * that plan (about 28 bytes per sample of a row and octave) through
 * `allocator` (NULL: malloc). */
geo_status geo_fbm2_grid(const geo_allocator *allocator, float x0, float dx, float y0, float dy, uint32_t width,
                         uint32_t height, const geo_fbm_options *options, uint32_t seed, float *out, size_t stride);

#ifdef __cplusplus
}
#endif

#endif /* GEO_NOISE_H */
