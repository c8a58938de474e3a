/* Curves (book §8.7–8.11, §8.14–8.15): Bézier curves of any degree, Hermite,
 * cardinal / Catmull-Rom, natural cubic and uniform cubic B-splines, with
 * evaluation by de Casteljau, Bernstein blending, Horner's rule and forward
 * differencing, and adaptive subdivision by a flatness tolerance.
 *
 * Every spline type is converted to a chain of Bézier segments (geo_curve)
 * when it is built, so one set of evaluators serves them all: a cardinal
 * segment is a cubic Hermite segment, which is a cubic Bézier segment with
 * inner points p_k + m_k / 3 and p_{k+1} - m_{k+1} / 3. Control points are
 * kept in double precision; the curve parameter of segment s runs over
 * [s, s + 1].
 */
#ifndef GEO_CURVE_H
#define GEO_CURVE_H

#include <stdbool.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Highest Bézier degree the evaluators accept (de Casteljau works in a stack buffer). */
#define GEO_BEZIER_MAX_DEGREE 32

/* ---- single Bézier segments: `control` holds degree + 1 points (xyz, double) ---- */

/* de Casteljau: repeated linear interpolation (§8.9), numerically the most robust. */
void geo_bezier_eval_casteljau(const double *control, uint32_t degree, double u, double out[3]);
/* The sum of control points weighted by the Bernstein blending functions (§8.9). */
void geo_bezier_eval_bernstein(const double *control, uint32_t degree, double u, double out[3]);
/* Fast paths: quadratic (3 points) and cubic (4 points) Bernstein sums. */
void geo_bezier_eval_quadratic(const double control[9], double u, double out[3]);
void geo_bezier_eval_cubic(const double control[12], double u, double out[3]);
/* Power-basis coefficients: out[k * 3 + c] is the u^k coefficient of coordinate c. */
void geo_bezier_to_power(const double *control, uint32_t degree, double *out);
/* Horner's rule (§8.14) on power-basis coefficients of the given degree. */
void geo_power_eval_horner(const double *coefficients, uint32_t degree, double u, double out[3]);
/* Control points of the derivative (the hodograph): `degree` points into out. */
void geo_bezier_derivative(const double *control, uint32_t degree, double *out);
/* Splits at u into two segments of the same degree (de Casteljau); each of
 * left/right receives degree + 1 points; either may be NULL. */
void geo_bezier_split(const double *control, uint32_t degree, double u, double *left, double *right);

/* Forward differencing (§8.14): writes the points at u = i / steps for
 * i = 0..steps (steps + 1 points, xyz float) using only additions after the
 * setup. The differences are set up afresh from the polynomial (in double)
 * every 64-256 points, and between restarts four neighbouring points advance
 * side by side as float offsets from the block's exact first point, so the
 * deviation from direct evaluation stays within a few float ulps of the
 * curve's size at any step count (plain float accumulation drifts without
 * bound). Other degrees accumulate in double, restarted the same way. */
void geo_power_forward_difference(const double *coefficients, uint32_t degree, uint32_t steps, float *out);

/* Cubic Hermite segment from end points and end tangents (§8.8), as Bézier points. */
void geo_hermite_to_bezier(const double p0[3], const double m0[3], const double p1[3], const double m1[3],
                           double out[12]);

/* ---- spline chains --------------------------------------------------------- */

typedef enum geo_curve_type {
    GEO_CURVE_BEZIER = 0,   /* chain of Bézier segments of `degree` sharing end points (count = degree*k + 1) */
    GEO_CURVE_CATMULL_ROM,  /* interpolating; cardinal with tension 0 (§8.10) */
    GEO_CURVE_CARDINAL,     /* interpolating with tangents (1 - tension)/2 * (p[k+1] - p[k-1]) */
    GEO_CURVE_BSPLINE,      /* uniform cubic B-spline, approximating (§8.11) */
    GEO_CURVE_NATURAL,      /* natural cubic spline through the points, C2 (§8.7) */
    GEO_CURVE_HERMITE       /* points alternate position, tangent: p0 m0 p1 m1 ... */
} geo_curve_type;

typedef enum geo_curve_parameterization {
    GEO_PARAM_UNIFORM = 0,  /* equal parameter steps between points */
    GEO_PARAM_CENTRIPETAL,  /* steps ∝ sqrt(chord length): no cusps or self-loops (Yuksel et al. 2011) */
    GEO_PARAM_CHORDAL       /* steps ∝ chord length */
} geo_curve_parameterization;

/* "bezier", "catmull-rom", "cardinal", "bspline", "natural", "hermite"; and
 * "uniform", "centripetal", "chordal". from_name returns
 * GEO_ERR_INVALID_ARGUMENT for any other name (*out unchanged; the message
 * lists the valid names). */
const char *geo_curve_type_name(geo_curve_type type);
geo_status geo_curve_type_from_name(const char *name, geo_curve_type *out);
const char *geo_curve_parameterization_name(geo_curve_parameterization parameterization);
geo_status geo_curve_parameterization_from_name(const char *name, geo_curve_parameterization *out);

typedef struct geo_curve_options {
    geo_curve_type type;
    /* GEO_CURVE_BEZIER: segment degree (0: 3). */
    uint32_t degree;
    /* Cardinal tension in Hearn & Baker's sense: 0 is Catmull-Rom (the book's
     * "t = 1/2", which is the tangent scale (1 - tension) / 2), 1 gives zero
     * tangents. Ignored by the other types. */
    float tension;
    /* Catmull-Rom / cardinal / natural: knot spacing. */
    geo_curve_parameterization parameterization;
    /* Closed loop through the points (Catmull-Rom, cardinal, B-spline). */
    bool closed;
} geo_curve_options;
geo_curve_options geo_curve_options_default(void);

typedef struct geo_curve {
    uint32_t degree;
    uint32_t segment_count;
    double *control; /* segment_count * (degree + 1) * 3; the end point of a segment repeats as the next start */
    const geo_allocator *allocator;
} geo_curve;

/* Builds the Bézier chain of a spline through/near `count` points (xyz float,
 * strided). Fails with GEO_ERR_INVALID_DATA on non-finite points or a count
 * that does not suit the type, GEO_ERR_INVALID_ARGUMENT on bad options. */
geo_status geo_curve_create(geo_stream points, uint32_t count, const geo_curve_options *options,
                            const geo_allocator *allocator, geo_curve **out);
void geo_curve_destroy(geo_curve *curve);

/* C0 / G1 / C1 at the join between segment s and s + 1 (§8.9): C1 when the
 * three control points around the join are collinear and equally spaced. */
typedef enum geo_continuity { GEO_CONTINUITY_NONE = 0, GEO_CONTINUITY_C0, GEO_CONTINUITY_G1, GEO_CONTINUITY_C1 } geo_continuity;
geo_continuity geo_curve_join_continuity(const geo_curve *curve, uint32_t segment, double tolerance);
/* Moves the control point after each join so every join is C1 (mirrors the
 * point before it through the join), or only G1 (keeps its distance). */
void geo_curve_make_smooth(geo_curve *curve, bool c1);

typedef enum geo_eval_method {
    GEO_EVAL_FORWARD_DIFFERENCE = 0, /* the fast path for uniform steps (§8.14) */
    GEO_EVAL_CASTELJAU,
    GEO_EVAL_BERNSTEIN,
    GEO_EVAL_HORNER
} geo_eval_method;
/* "fd", "casteljau", "bernstein", "horner"; from_name: GEO_ERR_INVALID_ARGUMENT for any other. */
const char *geo_eval_method_name(geo_eval_method method);
geo_status geo_eval_method_from_name(const char *name, geo_eval_method *out);

/* Point at global parameter t in [0, segment_count] (clamped). */
void geo_curve_evaluate(const geo_curve *curve, double t, double out[3]);
/* Tangent (derivative with respect to t) at t. */
void geo_curve_tangent(const geo_curve *curve, double t, double out[3]);
/* Bounding box diagonal of the control points (the curve lies in their hull). */
double geo_curve_extent(const geo_curve *curve);

/* Number of points geo_curve_sample writes: segment_count * steps + 1. */
uint64_t geo_curve_sample_count(const geo_curve *curve, uint32_t steps_per_segment);
/* Uniform samples, `steps_per_segment` per segment, by the chosen method,
 * into out (xyz float, geo_curve_sample_count points). */
geo_status geo_curve_sample(const geo_curve *curve, uint32_t steps_per_segment, geo_eval_method method,
                            float *out);

typedef struct geo_flatten_options {
    /* Stop halving when the curve's midpoint lies within this distance of the
     * chord (§8.15). 0: 1e-3 of the curve's extent. */
    double tolerance;
    uint32_t max_depth; /* 0: 16 halvings per segment */
} geo_flatten_options;
geo_flatten_options geo_flatten_options_default(void);

typedef struct geo_curve_stats {
    uint32_t points;
    uint32_t max_depth_reached;
    double max_chord_error; /* largest midpoint-to-chord distance among accepted pieces */
} geo_curve_stats;

/* Appends the curve to `mesh` as one polyline (OBJ `l`): uniform with
 * `steps_per_segment` > 0, else adaptive by the flatness options. */
geo_status geo_curve_to_polyline(const geo_curve *curve, uint32_t steps_per_segment,
                                 const geo_flatten_options *flatten, geo_mesh *mesh, geo_curve_stats *stats);

/* ---- files ----------------------------------------------------------------------- */

/* Reads a plain text point list: one point per line as "x y" or "x y z"
 * (spaces, tabs or commas between numbers; '#' starts a comment; blank
 * lines are skipped). *points (xyz float, z = 0 for 2D lines) is allocated
 * with `allocator` and has *count * 3 floats. Errors name "path:line". */
geo_status geo_points_read(const char *path, const geo_allocator *allocator, float **points, uint32_t *count);
geo_status geo_points_read_memory(const void *data, size_t size, const char *name, const geo_allocator *allocator,
                                  float **points, uint32_t *count);
void geo_points_free(const geo_allocator *allocator, float *points, uint32_t count);

/* Writes the mesh's polylines (and points, as dots) as an SVG drawing of
 * their x/y projection, y up, scaled to fit `size` pixels; atomically. */
geo_status geo_polyline_write_svg(const char *path, const geo_mesh *mesh, uint32_t size);

#ifdef __cplusplus
}
#endif

#endif /* GEO_CURVE_H */
