/* geo_mesh queries: triangle counts, bounds (box and sphere), diagonal,
 * area and volume. */
#include <math.h>
#include <string.h>

#include "geo/mesh.h"
#include "geo/vecmath.h"

bool geo_mesh_is_triangles(const geo_mesh *m)
{
    if (m->face_offsets[m->face_count] != (uint64_t)m->face_count * 3)
        return false;
    for (uint32_t f = 0; f < m->face_count; f++)
        if (geo_mesh_face_size(m, f) != 3)
            return false;
    return true;
}

uint64_t geo_mesh_triangle_count(const geo_mesh *m)
{
    uint64_t t = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        uint32_t n = geo_mesh_face_size(m, f);
        t += n >= 3 ? n - 2 : 0;
    }
    return t;
}

void geo_mesh_bounds(const geo_mesh *m, geo_bounds *out)
{
    memset(out, 0, sizeof *out);
    if (m->vertex_count == 0)
        return;
    const float *p = m->positions;
    geo_vec3 lo = geo_v3_load(p), hi = lo;
    for (uint32_t i = 1; i < m->vertex_count; i++) {
        geo_vec3 v = geo_v3_load(p + (size_t)i * 3);
        lo = geo_v3_min(lo, v);
        hi = geo_v3_max(hi, v);
    }
    geo_v3_store(lo, out->min);
    geo_v3_store(hi, out->max);

    /* Ritter's bounding sphere: start from a far pair of points, then grow
     * the sphere to take in every point that lies outside. Within ~5% of the
     * minimal sphere, one pass, exact containment. Done in double so the
     * final radius really contains every float point. */
    double c[3], r;
    uint32_t a = 0, b = 0;
    double best = -1;
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        double d = 0;
        for (int k = 0; k < 3; k++) {
            double t = (double)p[(size_t)i * 3 + k] - p[k];
            d += t * t;
        }
        if (d > best) {
            best = d;
            a = i;
        }
    }
    best = -1;
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        double d = 0;
        for (int k = 0; k < 3; k++) {
            double t = (double)p[(size_t)i * 3 + k] - p[(size_t)a * 3 + k];
            d += t * t;
        }
        if (d > best) {
            best = d;
            b = i;
        }
    }
    for (int k = 0; k < 3; k++)
        c[k] = 0.5 * ((double)p[(size_t)a * 3 + k] + p[(size_t)b * 3 + k]);
    r = 0.5 * sqrt(best);
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        double d[3], len2 = 0;
        for (int k = 0; k < 3; k++) {
            d[k] = p[(size_t)i * 3 + k] - c[k];
            len2 += d[k] * d[k];
        }
        if (len2 > r * r) {
            double len = sqrt(len2);
            double nr = 0.5 * (r + len);
            for (int k = 0; k < 3; k++)
                c[k] += d[k] * ((nr - r) / len);
            r = nr;
        }
    }
    /* Absorb rounding so every point is inside the float sphere. */
    double worst = 0;
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        double len2 = 0;
        for (int k = 0; k < 3; k++) {
            double t = p[(size_t)i * 3 + k] - (double)(float)c[k];
            len2 += t * t;
        }
        if (len2 > worst)
            worst = len2;
    }
    for (int k = 0; k < 3; k++)
        out->center[k] = (float)c[k];
    out->radius = (float)sqrt(worst);
    if ((double)out->radius * out->radius < worst)
        out->radius = nextafterf(out->radius, INFINITY);
}

double geo_mesh_diagonal(const geo_mesh *m)
{
    geo_bounds b;
    geo_mesh_bounds(m, &b);
    double d = 0;
    for (int k = 0; k < 3; k++)
        d += ((double)b.max[k] - b.min[k]) * ((double)b.max[k] - b.min[k]);
    return sqrt(d);
}

double geo_mesh_area(const geo_mesh *m)
{
    double area = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t n = geo_mesh_face_size(m, f);
        const float *p0 = m->positions + (size_t)c[0] * 3;
        for (uint32_t i = 1; i + 1 < n; i++) {
            const float *p1 = m->positions + (size_t)c[i] * 3, *p2 = m->positions + (size_t)c[i + 1] * 3;
            double e1[3], e2[3];
            for (int k = 0; k < 3; k++) {
                e1[k] = (double)p1[k] - p0[k];
                e2[k] = (double)p2[k] - p0[k];
            }
            double x = e1[1] * e2[2] - e1[2] * e2[1];
            double y = e1[2] * e2[0] - e1[0] * e2[2];
            double z = e1[0] * e2[1] - e1[1] * e2[0];
            area += 0.5 * sqrt(x * x + y * y + z * z);
        }
    }
    return area;
}

double geo_mesh_volume(const geo_mesh *m)
{
    /* Sum of signed tetrahedra from the origin (divergence theorem). */
    double vol = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t n = geo_mesh_face_size(m, f);
        const float *a = m->positions + (size_t)c[0] * 3;
        for (uint32_t i = 1; i + 1 < n; i++) {
            const float *b = m->positions + (size_t)c[i] * 3, *d = m->positions + (size_t)c[i + 1] * 3;
            vol += (double)a[0] * ((double)b[1] * d[2] - (double)b[2] * d[1]) -
                   (double)a[1] * ((double)b[0] * d[2] - (double)b[2] * d[0]) +
                   (double)a[2] * ((double)b[0] * d[1] - (double)b[1] * d[0]);
        }
    }
    return vol / 6.0;
}
