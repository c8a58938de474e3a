/* Heightfields (book §9.2, §9.6, §13.10): fractal and spectral terrain
 * generators, noise terrains, erosion, heightfield -> mesh, and geomipmapping.
 *
 * A heightfield is a row-major width x height grid of floats, sample (x, y)
 * at data[y * width + x]. Generators write into an existing heightfield, so a
 * caller that generates repeatedly pays for the pages once; geo_heightfield_create
 * checks the size against a memory limit before it allocates anything.
 *
 * Determinism: the same options and seed give the same bits at every
 * optimisation level and on every x86-64 (these sources are compiled with
 * -ffp-contract=off and use no libm transcendental functions). The FFT method
 * is deterministic for a given FFTW build and CPU (FFTW picks its codelets
 * by the CPU's vector extensions).
 */
#ifndef GEO_TERRAIN_H
#define GEO_TERRAIN_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"
#include "geo/noise.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct geo_heightfield {
    uint32_t width, height;
    float *data; /* width * height samples, row-major */
    const geo_allocator *allocator;
    void *block;        /* the allocation behind data (private) */
    size_t block_bytes; /* its size (private) */
} geo_heightfield;

/* Default limit on the bytes a terrain operation may allocate (1 GiB). */
#define GEO_TERRAIN_MEMORY_LIMIT_DEFAULT GEO_MEMORY_LIMIT_DEFAULT
/* Largest side accepted by any generator. */
#define GEO_TERRAIN_MAX_SIZE 65537u

/* Creates a zeroed width x height heightfield. Fails with GEO_ERR_LIMIT,
 * before allocating, when it would take more than `memory_limit` bytes
 * (0: GEO_TERRAIN_MEMORY_LIMIT_DEFAULT) or a side exceeds GEO_TERRAIN_MAX_SIZE. */
geo_status geo_heightfield_create(const geo_allocator *allocator, uint32_t width, uint32_t height,
                                  uint64_t memory_limit, geo_heightfield **out);
void geo_heightfield_destroy(geo_heightfield *field);

typedef struct geo_heightfield_summary {
    float min, max;
    double mean;
} geo_heightfield_summary;
void geo_heightfield_summarize(const geo_heightfield *field, geo_heightfield_summary *out);
/* Affinely maps the samples onto [lo, hi] (a constant field becomes lo). */
void geo_heightfield_normalize(geo_heightfield *field, float lo, float hi);

/* ---- generators -------------------------------------------------------- */

/* 1D random midpoint displacement (§9.2, Figures 90-91): `count` = 2^n + 1
 * samples from out[0] = out[count-1] = 0; the offset at level k is scaled
 * by 2^(-k * roughness) (roughness = Hurst exponent H in (0, 1], 0: 0.5). */
geo_status geo_terrain_midpoint_1d(float *out, uint32_t count, float roughness, uint32_t seed);

/* Diamond-square (§9.2, Figure 93) on a (2^n + 1)^2 field: each phase
 * interpolates the centre of a square (then of a diamond) from its four
 * neighbours and adds a uniform random offset scaled by the current spacing
 * to the power H = (beta - 2) / 2; the spacing shrinks by 1/sqrt(2) per
 * phase, so the offset shrinks by 2^(-H/2) per phase — 1/sqrt(2) for the
 * book's H = 1, beta = 4 (the default, beta = 0). beta is the exponent of
 * the power spectrum, 1/|f|^beta, in [2, 4.5]; the offsets of the two finest
 * levels are calibrated so that the measured slope
 * (geo_heightfield_spectral_slope) is beta within 0.1 over the whole fit
 * range (see terrain.c). Beyond 4.5 the interpolation's own spectrum
 * (about 1/|f|^4.8) caps the slope. `wrap` makes the field seamless (the
 * last row and column repeat the first), so it tiles with period 2^n.
 * Values are not normalised. */
geo_status geo_terrain_diamond_square(geo_heightfield *field, float beta, bool wrap, uint32_t seed);

/* Square-square (§9.2 Figure 94, §9.6): a resolution pyramid from 1 x 1 to
 * 2^n x 2^n; each level splits every sample into a 2 x 2 block with the
 * (9, 3, 3, 1)/16 filter over the 2 x 2 neighbourhood and adds noise whose
 * amplitude is proportional to the spacing to the power H = (beta - 2) / 2,
 * beta in [2, 6] (0: 4), the two finest levels calibrated as for
 * diamond-square. Periodic. The field must be 2^n x 2^n; it receives the
 * finest level. */
geo_status geo_terrain_square_square(geo_heightfield *field, float beta, uint32_t seed);

/* The whole square-square pyramid: level[k] is 2^k x 2^k for k = 0 .. levels - 1
 * (level[0] the single starting sample, 0), each the (9, 3, 3, 1)/16
 * refinement of the previous plus that level's noise; the finest level is
 * bit for bit what geo_terrain_square_square gives for the same size, beta
 * and seed. The pyramid owns its heightfields: free it all with
 * geo_terrain_pyramid_destroy. */
typedef struct geo_terrain_pyramid {
    uint32_t levels;
    geo_heightfield **level;
    const geo_allocator *allocator; /* private */
    uint32_t capacity;              /* private */
} geo_terrain_pyramid;
/* `size` = 2^n; fails with GEO_ERR_LIMIT, before allocating, when all levels
 * together exceed `memory_limit` (0: GEO_TERRAIN_MEMORY_LIMIT_DEFAULT). */
geo_status geo_terrain_square_square_pyramid(const geo_allocator *allocator, uint32_t size, float beta, uint32_t seed,
                                             uint64_t memory_limit, geo_terrain_pyramid **out);
void geo_terrain_pyramid_destroy(geo_terrain_pyramid *pyramid);

/* FFT spectral synthesis (§9.6): a random spectrum (approximately Gaussian
 * real and imaginary parts) with amplitude 1/|f|^(beta/2), so the power
 * spectrum falls as 1/|f|^beta (beta = 2 is the book's 1/|f| filter), then an
 * inverse real FFT (FFTW, FFTW_ESTIMATE, thread-safe planning). Seamless by
 * construction. Any even size; powers of two are fastest. Needs FFTW:
 * GEO_ERR_UNSUPPORTED without it. */
geo_status geo_terrain_fft(geo_heightfield *field, float beta, uint32_t seed);

/* Noise terrain: fBm / ridged / turbulence (options->kind; octaves = 1 gives
 * plain Perlin or simplex noise) sampled at (x, y) * frequency / width, where
 * frequency is the base octave's cells across the map (0: 8). With `tile`
 * the Perlin lattice wraps, so the map tiles seamlessly (needs an integer
 * frequency). */
geo_status geo_terrain_noise(geo_heightfield *field, const geo_fbm_options *options, float frequency,
                             bool tile, uint32_t seed);

/* ---- erosion ----------------------------------------------------------- */

typedef struct geo_thermal_options {
    uint32_t iterations; /* 0: 50 */
    float talus;         /* height difference per cell above which material slides (0: 4 / width) */
    float rate;          /* fraction of the excess moved per iteration (0: 0.5) */
} geo_thermal_options;
/* Thermal weathering (Musgrave et al. 1989): material above the talus slope
 * moves to lower neighbours. Conserves the total height. */
geo_status geo_terrain_erode_thermal(geo_heightfield *field, const geo_thermal_options *options);

typedef struct geo_hydraulic_options {
    uint32_t droplets;     /* 0: width * height / 4 */
    uint32_t max_steps;    /* per droplet, 0: 64 */
    float inertia;         /* 0: 0.05 */
    float capacity;        /* sediment capacity factor, 0: 4 */
    float erosion;         /* 0: 0.3 */
    float deposition;      /* 0: 0.3 */
    float evaporation;     /* 0: 0.01 */
    float min_slope;       /* 0: 0.01 */
    uint32_t seed;
} geo_hydraulic_options;
/* Droplet hydraulic erosion (particle-based, after Beyer 2015): seeded
 * droplets run downhill, eroding and depositing bilinearly. */
geo_status geo_terrain_erode_hydraulic(geo_heightfield *field, const geo_hydraulic_options *options);

/* ---- all-in-one, for the CLI -------------------------------------------- */

typedef enum geo_terrain_method {
    GEO_TERRAIN_FFT = 0,
    GEO_TERRAIN_DIAMOND_SQUARE,
    GEO_TERRAIN_SQUARE_SQUARE,
    GEO_TERRAIN_MIDPOINT,   /* a 1D profile: height 1 */
    GEO_TERRAIN_PERLIN,
    GEO_TERRAIN_SIMPLEX,
    GEO_TERRAIN_FBM,
    GEO_TERRAIN_RIDGED,
    GEO_TERRAIN_TURBULENCE
} geo_terrain_method;

/* "fft", "diamond-square", ...; GEO_ERR_INVALID_ARGUMENT for any other name
 * (*out unchanged; the message lists the valid names). */
geo_status geo_terrain_method_from_name(const char *name, geo_terrain_method *out);
const char *geo_terrain_method_name(geo_terrain_method method);

typedef struct geo_terrain_options {
    geo_terrain_method method;
    uint32_t size;        /* side; 0: 257 (diamond-square), 256 (others) */
    uint32_t seed;
    float beta;           /* power-spectrum exponent: fft (0: 2), diamond-square and square-square
                             (0: from roughness, beta = 2H + 2) */
    float roughness;      /* midpoint, diamond-square, square-square: H, 0: 1 (2D) or 0.5 (1D);
                             diamond-square and square-square use it only when beta is 0 */
    float frequency;      /* noise: base cells across the map, 0: 8 */
    geo_fbm_options fbm;  /* noise octaves, lacunarity, gain (kind is set by the method) */
    bool tile;            /* seamless: diamond-square wrap, periodic noise (fft, square-square always) */
    bool reject_bad_size; /* fail on a size the method cannot use instead of rounding it up */
    /* Worker threads for the noise methods, 0: every core; the field has the
     * same bits for any count. 16 bits, in what was padding, so the struct
     * keeps its size and every later field its offset. */
    uint16_t threads;
    uint64_t memory_limit;/* 0: GEO_TERRAIN_MEMORY_LIMIT_DEFAULT */
    const geo_allocator *allocator; /* for the heightfield and scratch; NULL: the C library */
} geo_terrain_options;
geo_terrain_options geo_terrain_options_default(void);

typedef struct geo_terrain_stats {
    uint32_t requested_size, width, height;
    bool size_rounded;    /* the size was rounded to one the method needs */
    char warning[160];    /* why, when size_rounded */
    uint64_t bytes;       /* peak bytes allocated */
} geo_terrain_stats;

/* Size a method needs for a requested side: 2^n + 1 (diamond-square, midpoint),
 * 2^n (square-square), even (fft), any >= 2 (noise). Rounds up. */
uint32_t geo_terrain_valid_size(geo_terrain_method method, uint32_t size);

geo_status geo_terrain_generate(const geo_terrain_options *options, geo_heightfield **out,
                                geo_terrain_stats *stats);

/* ---- analysis ----------------------------------------------------------- */

/* beta_measured: minus the least-squares slope of log power against log |f|
 * over the radially averaged power spectrum of the n x n block at (0, 0):
 * mean removed, |f| in cycles per block from 1 up to n/4 (excluding DC and
 * the highest octave), radial bins 4 per octave each giving its mean log
 * power at its mean log |f|, weighted by its sample count. `window` applies
 * a Hann window first (for fields that do not tile). Needs FFTW. */
geo_status geo_heightfield_spectral_slope(const geo_heightfield *field, uint32_t n, bool window,
                                          double *beta);
/* The same fit over f_lo <= |f| < f_hi (1 <= f_lo < f_hi <= n/2). */
geo_status geo_heightfield_spectral_slope_range(const geo_heightfield *field, uint32_t n, bool window, double f_lo,
                                                double f_hi, double *beta);

/* ---- meshes ------------------------------------------------------------- */

typedef struct geo_terrain_mesh_options {
    float cell_size;    /* horizontal spacing of samples, 0: 1 */
    float height_scale; /* vertical scale, 0: 1 */
    uint64_t memory_limit; /* bytes of the mesh (or the LOD mesh's work), 0: GEO_TERRAIN_MEMORY_LIMIT_DEFAULT */
} geo_terrain_mesh_options;

/* Bytes of geo_heightfield_to_mesh's result for a width x height field,
 * checked against memory_limit before it allocates; known from the size
 * alone, so a caller can refuse a request before generating the field. */
uint64_t geo_terrain_mesh_bytes(uint32_t width, uint32_t height);

/* The full grid: vertex (x, y) at (x * cell, h * height_scale, y * cell)
 * (y up), with normals from central differences and UVs in [0, 1]; two
 * triangles per cell, counter-clockwise seen from above. */
geo_status geo_heightfield_to_mesh(const geo_heightfield *field, const geo_terrain_mesh_options *options,
                                   geo_mesh **out);

/* Geomipmapping (§13.10): the field ((2^n + 1)^2) is cut into patches of
 * patch_size = 2^p + 1 samples; each patch is drawn at the coarsest level l
 * (vertex step 2^l) whose precomputed height error stays within the error
 * the camera allows there, levels of neighbours differ by at most one, and
 * each patch is built of 3 x 3-vertex blocks fanned around their centre
 * (Figure 152), so a side next to a coarser patch merges its two triangles
 * into one by skipping the middle vertex: no cracks, no T-junctions. */
typedef struct geo_terrain_lod_options {
    float eye[3];            /* camera position in mesh coordinates */
    float pixel_error;       /* allowed screen-space error in pixels, 0: 1 */
    float viewport_height;   /* pixels, 0: 1080 */
    float fov_y_degrees;     /* 0: 60 */
    float max_error;         /* cap on the allowed world-space height error, 0: none */
    uint32_t patch_size;     /* 2^p + 1 with p >= 1, 0: 33 */
    geo_terrain_mesh_options mesh;
} geo_terrain_lod_options;

typedef struct geo_terrain_lod_stats {
    uint32_t patches, levels;          /* patch count, levels per patch (p) */
    uint32_t level_histogram[16];      /* patches drawn at each level */
    uint32_t vertices, triangles;
    uint32_t full_triangles;           /* of the full-resolution grid */
    float max_error_bound;             /* largest precomputed error of a drawn patch (world units) */
} geo_terrain_lod_stats;

/* Allowed world-space error at distance d: pixel_error * d * 2 tan(fov/2) /
 * viewport_height, capped by max_error when that is > 0. */
float geo_terrain_lod_allowed_error(const geo_terrain_lod_options *options, float distance);

/* The LOD mesh; if `patch_levels` is non-NULL it receives the level of each
 * patch (row-major, patches_x * patches_y entries, patches_x = (width - 1) /
 * (patch_size - 1)) and `patch_allowed` the error each patch was allowed. */
geo_status geo_terrain_lod_mesh(const geo_heightfield *field, const geo_terrain_lod_options *options,
                                geo_mesh **out, geo_terrain_lod_stats *stats, uint8_t *patch_levels,
                                float *patch_allowed);

#ifdef __cplusplus
}
#endif

#endif /* GEO_TERRAIN_H */
