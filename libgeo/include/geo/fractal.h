/* Fractals (book §9.1-9.5): self-similar curves by initiator and generator,
 * statistically self-similar trees with leaves (graftals), self-squaring
 * sets (Mandelbrot, Julia) and the box-counting fractal dimension.
 */
#ifndef GEO_FRACTAL_H
#define GEO_FRACTAL_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"
#include "geo/raster.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Largest Koch depth (4^depth segments per initiator side). */
#define GEO_KOCH_MAX_DEPTH 10

/* The Koch curve (§9.2, Figure 84-85): the initiator segment (0,0)-(1,0) with
 * every segment replaced `depth` times by the 4-part generator; or the
 * snowflake, whose initiator is an equilateral triangle (closed polyline,
 * first vertex repeated at the end). One polyline in `out` (z = 0), no faces. */
geo_status geo_fractal_koch(uint32_t depth, bool snowflake, geo_mesh **out);
/* Bytes geo_fractal_koch takes at its peak (its points twice over, the
 * polyline), known from the depth alone; UINT64_MAX past GEO_KOCH_MAX_DEPTH. */
uint64_t geo_fractal_koch_bytes(uint32_t depth, bool snowflake);

/* Statistically self-similar branching tree (§9.2 Figures 87-89) whose last
 * level is replaced by leaves (§9.5 graftals). Zero fields mean defaults. */
typedef struct geo_tree_options {
    uint32_t depth;        /* branching levels, 0: 6 (at most 12) */
    uint32_t seed;
    uint32_t branches;     /* children per branch, 0: 3 (at most 8) */
    float length_ratio;    /* child / parent length, 0: 0.72 */
    float radius_ratio;    /* tip / base radius of a branch, 0: 0.65 */
    float spread_degrees;  /* angle of children to their parent, 0: 32 */
    float randomness;      /* relative jitter of angles and lengths, 0: 0.3; < 0: none */
    uint32_t sides;        /* sides of the generalised cylinders, 0: 6 */
    bool no_leaves;        /* keep the last level as branches */
    float leaf_size;       /* 0: 0.6 of the last branch's length */
    uint64_t memory_limit; /* bytes of the mesh as it grows; 0: GEO_MEMORY_LIMIT_DEFAULT (1 GiB) */
} geo_tree_options;

typedef struct geo_tree_stats {
    uint32_t branches, leaves;
} geo_tree_stats;

/* The tree as one triangle mesh with normals: trunk from (0,0,0) up +y with
 * length 1 and radius 0.05; branches are tapered generalised cylinders
 * (open at both ends), leaves are quads (two triangles). */
geo_status geo_fractal_tree(const geo_tree_options *options, geo_mesh **out, geo_tree_stats *stats);
/* The checks geo_fractal_tree makes before it builds anything, on their
 * own: options in range (GEO_ERR_INVALID_ARGUMENT), the part count and the
 * mesh's estimated bytes within their limits (GEO_ERR_LIMIT, the estimate
 * in the message). The mesh's size follows from the options alone, so a
 * caller can refuse a request before any work. */
geo_status geo_fractal_tree_check(const geo_tree_options *options);

/* Self-squaring fractals (§9.4): z <- z^2 + c, Mandelbrot (c = the pixel,
 * z0 = 0) or Julia (c fixed, z0 = the pixel), coloured by the smoothed
 * escape count; points that stay within the radius are black. */
typedef struct geo_escape_options {
    uint32_t width, height;   /* 0: 800 x 600 */
    double center[2];         /* view centre, 0,0 with zero scale: the set's usual frame */
    double scale;             /* view width in the complex plane, 0: 3.5 (Mandelbrot) / 3.2 (Julia) */
    uint32_t max_iterations;  /* 0: 256 */
    double radius;            /* escape radius, 0: 2 (the book's R^2 ~ 10 also works) */
    bool julia;
    double c[2];              /* Julia constant; the book's Figure 95 uses (0, 1) */
    uint64_t memory_limit;    /* bytes of the image; 0: GEO_MEMORY_LIMIT_DEFAULT (1 GiB) */
} geo_escape_options;

typedef struct geo_escape_stats {
    double inside_fraction;   /* pixels that never escaped */
} geo_escape_stats;

/* An RGB 8-bit image. */
geo_status geo_fractal_escape(const geo_escape_options *options, geo_image **out, geo_escape_stats *stats);
/* geo_fractal_escape's checks of its options and of the image's size
 * against memory_limit, on their own (see geo_fractal_tree_check). */
geo_status geo_fractal_escape_check(const geo_escape_options *options);

/* Box-counting dimension (§9.3, D = ln n / ln(1/s) for exact self-similar
 * sets): the least-squares slope of log N(s) against log(1/s), N(s) being
 * the number of boxes of side s the set touches, over box sizes halving
 * across the range each function below states. */
typedef struct geo_dimension_stats {
    double dimension;
    uint32_t scales;          /* box sizes in the fit */
    double smallest_box, largest_box;
} geo_dimension_stats;

/* Of the polylines of `mesh` (or, when it has none, its face edges),
 * projected onto the xy plane, on half-open boxes anchored at the minimum
 * corner. Box sizes in steps of 2^(1/4) from extent/4 down to the mean
 * segment length (at least 3 sizes). */
geo_status geo_fractal_dimension_lines(const geo_mesh *mesh, geo_dimension_stats *out);

/* Of the image's foreground: pixels darker than half the range (or lighter,
 * with `invert`). Box sizes from a quarter of the shorter side down to 2 px. */
geo_status geo_fractal_dimension_image(const geo_image *image, bool invert, geo_dimension_stats *out);

/* Polylines as SVG (xy, y flipped so +y is up), and back: the reader takes
 * the `points` of <polyline>/<polygon> elements (as this writer emits). */
geo_status geo_polylines_write_svg(const char *path, const geo_mesh *mesh);
geo_status geo_polylines_read_svg(const char *path, geo_mesh **out);

#ifdef __cplusplus
}
#endif

#endif /* GEO_FRACTAL_H */
