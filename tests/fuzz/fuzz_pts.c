/* libFuzzer target: the point-list reader of `geo curve --points` on
 * arbitrary bytes must fail cleanly or give finite points; short lists are
 * then run through every curve type the way the CLI does (build, uniform
 * and adaptive polylines), which must fail cleanly or give a valid mesh. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "geo/curve.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void polylines(const float *points, uint32_t count, geo_curve_type type, bool closed)
{
    geo_curve_options o = geo_curve_options_default();
    o.type = type;
    o.closed = closed;
    o.parameterization = (geo_curve_parameterization)(count % 3);
    geo_curve *curve;
    geo_stream stream = {points, 0};
    if (geo_curve_create(stream, count, &o, NULL, &curve) != GEO_OK)
        return;
    geo_mesh *mesh;
    if (geo_mesh_create(NULL, &mesh) == GEO_OK) {
        geo_flatten_options f = geo_flatten_options_default();
        f.max_depth = 6;
        if (geo_curve_to_polyline(curve, 4, NULL, mesh, NULL) == GEO_OK &&
            geo_curve_to_polyline(curve, 0, &f, mesh, NULL) == GEO_OK && geo_mesh_check(mesh) != GEO_OK)
            abort();
        geo_mesh_destroy(mesh);
    }
    geo_curve_destroy(curve);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    float *points;
    uint32_t count;
    if (geo_points_read_memory(data, size, "fuzz.pts", NULL, &points, &count) != GEO_OK)
        return 0;
    for (uint32_t i = 0; i < count * 3; i++)
        if (!isfinite(points[i]))
            abort();
    if (count <= 256) {
        static const geo_curve_type types[] = {GEO_CURVE_BEZIER,  GEO_CURVE_CATMULL_ROM, GEO_CURVE_CARDINAL,
                                               GEO_CURVE_BSPLINE, GEO_CURVE_NATURAL,     GEO_CURVE_HERMITE};
        for (size_t t = 0; t < sizeof types / sizeof types[0]; t++) {
            polylines(points, count, types[t], false);
            polylines(points, count, types[t], true);
        }
    }
    geo_points_free(NULL, points, count);
    return 0;
}
