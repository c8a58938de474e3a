/* Small vector and matrix helpers, inline and by value (book §4.1–4.6, §5–6).
 * Matrices are 4x4, column-major (OpenGL order): m[col * 4 + row]. */
#ifndef GEO_VECMATH_H
#define GEO_VECMATH_H

#include <math.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct geo_vec2 { float x, y; } geo_vec2;
typedef struct geo_vec3 { float x, y, z; } geo_vec3;
typedef struct geo_vec4 { float x, y, z, w; } geo_vec4;
typedef struct geo_mat4 { float m[16]; } geo_mat4;

static inline geo_vec3 geo_v3(float x, float y, float z) { geo_vec3 r = {x, y, z}; return r; }
static inline geo_vec3 geo_v3_load(const float *p) { geo_vec3 r = {p[0], p[1], p[2]}; return r; }
static inline void geo_v3_store(geo_vec3 v, float *p) { p[0] = v.x; p[1] = v.y; p[2] = v.z; }
static inline geo_vec3 geo_v3_add(geo_vec3 a, geo_vec3 b) { return geo_v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline geo_vec3 geo_v3_sub(geo_vec3 a, geo_vec3 b) { return geo_v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline geo_vec3 geo_v3_scale(geo_vec3 a, float s) { return geo_v3(a.x * s, a.y * s, a.z * s); }
static inline geo_vec3 geo_v3_mul(geo_vec3 a, geo_vec3 b) { return geo_v3(a.x * b.x, a.y * b.y, a.z * b.z); }
static inline float geo_v3_dot(geo_vec3 a, geo_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline geo_vec3 geo_v3_cross(geo_vec3 a, geo_vec3 b)
{
    return geo_v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline float geo_v3_length(geo_vec3 a) { return sqrtf(geo_v3_dot(a, a)); }
static inline geo_vec3 geo_v3_lerp(geo_vec3 a, geo_vec3 b, float t)
{
    return geo_v3(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, a.z + (b.z - a.z) * t);
}
static inline geo_vec3 geo_v3_min(geo_vec3 a, geo_vec3 b)
{
    return geo_v3(a.x < b.x ? a.x : b.x, a.y < b.y ? a.y : b.y, a.z < b.z ? a.z : b.z);
}
static inline geo_vec3 geo_v3_max(geo_vec3 a, geo_vec3 b)
{
    return geo_v3(a.x > b.x ? a.x : b.x, a.y > b.y ? a.y : b.y, a.z > b.z ? a.z : b.z);
}
/* Unit vector, or the zero vector when the input has no direction. */
static inline geo_vec3 geo_v3_normalize(geo_vec3 a)
{
    float len = geo_v3_length(a);
    return len > 0.0f ? geo_v3_scale(a, 1.0f / len) : geo_v3(0.0f, 0.0f, 0.0f);
}

/* The same in double on plain arrays, for the library's double-precision
 * paths (planes, frames, normals). Each is the textbook expression in the
 * textbook order, left to right, so a caller that spelled it out gets the
 * same bits from the helper. */
static inline double geo_d3_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static inline double geo_d3_length(const double a[3]) { return sqrt(geo_d3_dot(a, a)); }
static inline void geo_d3_sub(const double a[3], const double b[3], double out[3])
{
    double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
    out[0] = x, out[1] = y, out[2] = z;
}
/* out may be a or b. */
static inline void geo_d3_cross(const double a[3], const double b[3], double out[3])
{
    double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
    out[0] = x, out[1] = y, out[2] = z;
}
/* Divides by the length (not a multiply by its inverse); a zero vector
 * stays zero. */
static inline void geo_d3_normalize(double v[3])
{
    double len = geo_d3_length(v);
    if (len > 0)
        for (int k = 0; k < 3; k++)
            v[k] /= len;
}

static inline geo_mat4 geo_m4_identity(void)
{
    geo_mat4 r = {{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}};
    return r;
}
static inline geo_mat4 geo_m4_mul(geo_mat4 a, geo_mat4 b)
{
    geo_mat4 r;
    for (int c = 0; c < 4; c++)
        for (int row = 0; row < 4; row++) {
            float s = 0.0f;
            for (int k = 0; k < 4; k++)
                s += a.m[k * 4 + row] * b.m[c * 4 + k];
            r.m[c * 4 + row] = s;
        }
    return r;
}
static inline geo_mat4 geo_m4_transpose(geo_mat4 a)
{
    geo_mat4 r;
    for (int c = 0; c < 4; c++)
        for (int row = 0; row < 4; row++)
            r.m[c * 4 + row] = a.m[row * 4 + c];
    return r;
}
static inline geo_mat4 geo_m4_translate(float x, float y, float z)
{
    geo_mat4 r = geo_m4_identity();
    r.m[12] = x; r.m[13] = y; r.m[14] = z;
    return r;
}
static inline geo_mat4 geo_m4_scale(float x, float y, float z)
{
    geo_mat4 r = geo_m4_identity();
    r.m[0] = x; r.m[5] = y; r.m[10] = z;
    return r;
}
/* Rotation by `radians` about the unit axis (ax, ay, az), right-handed (§6.3). */
static inline geo_mat4 geo_m4_rotate(float radians, float ax, float ay, float az)
{
    float c = cosf(radians), s = sinf(radians), t = 1.0f - c;
    geo_mat4 r = {{t * ax * ax + c, t * ax * ay + s * az, t * ax * az - s * ay, 0,
                   t * ax * ay - s * az, t * ay * ay + c, t * ay * az + s * ax, 0,
                   t * ax * az + s * ay, t * ay * az - s * ax, t * az * az + c, 0,
                   0, 0, 0, 1}};
    return r;
}
static inline geo_vec3 geo_m4_transform_point(geo_mat4 a, geo_vec3 p)
{
    float x = a.m[0] * p.x + a.m[4] * p.y + a.m[8] * p.z + a.m[12];
    float y = a.m[1] * p.x + a.m[5] * p.y + a.m[9] * p.z + a.m[13];
    float z = a.m[2] * p.x + a.m[6] * p.y + a.m[10] * p.z + a.m[14];
    float w = a.m[3] * p.x + a.m[7] * p.y + a.m[11] * p.z + a.m[15];
    if (w != 1.0f && w != 0.0f) {
        x /= w; y /= w; z /= w;
    }
    return geo_v3(x, y, z);
}
static inline geo_vec3 geo_m4_transform_direction(geo_mat4 a, geo_vec3 d)
{
    return geo_v3(a.m[0] * d.x + a.m[4] * d.y + a.m[8] * d.z,
                  a.m[1] * d.x + a.m[5] * d.y + a.m[9] * d.z,
                  a.m[2] * d.x + a.m[6] * d.y + a.m[10] * d.z);
}
/* Inverse of a general 4x4 matrix by cofactors; returns 0 when singular. */
static inline int geo_m4_invert(geo_mat4 a, geo_mat4 *out)
{
    const float *m = a.m;
    float inv[16];
    inv[0] = m[5] * m[10] * m[15] - m[5] * m[11] * m[14] - m[9] * m[6] * m[15] + m[9] * m[7] * m[14] + m[13] * m[6] * m[11] - m[13] * m[7] * m[10];
    inv[4] = -m[4] * m[10] * m[15] + m[4] * m[11] * m[14] + m[8] * m[6] * m[15] - m[8] * m[7] * m[14] - m[12] * m[6] * m[11] + m[12] * m[7] * m[10];
    inv[8] = m[4] * m[9] * m[15] - m[4] * m[11] * m[13] - m[8] * m[5] * m[15] + m[8] * m[7] * m[13] + m[12] * m[5] * m[11] - m[12] * m[7] * m[9];
    inv[12] = -m[4] * m[9] * m[14] + m[4] * m[10] * m[13] + m[8] * m[5] * m[14] - m[8] * m[6] * m[13] - m[12] * m[5] * m[10] + m[12] * m[6] * m[9];
    inv[1] = -m[1] * m[10] * m[15] + m[1] * m[11] * m[14] + m[9] * m[2] * m[15] - m[9] * m[3] * m[14] - m[13] * m[2] * m[11] + m[13] * m[3] * m[10];
    inv[5] = m[0] * m[10] * m[15] - m[0] * m[11] * m[14] - m[8] * m[2] * m[15] + m[8] * m[3] * m[14] + m[12] * m[2] * m[11] - m[12] * m[3] * m[10];
    inv[9] = -m[0] * m[9] * m[15] + m[0] * m[11] * m[13] + m[8] * m[1] * m[15] - m[8] * m[3] * m[13] - m[12] * m[1] * m[11] + m[12] * m[3] * m[9];
    inv[13] = m[0] * m[9] * m[14] - m[0] * m[10] * m[13] - m[8] * m[1] * m[14] + m[8] * m[2] * m[13] + m[12] * m[1] * m[10] - m[12] * m[2] * m[9];
    inv[2] = m[1] * m[6] * m[15] - m[1] * m[7] * m[14] - m[5] * m[2] * m[15] + m[5] * m[3] * m[14] + m[13] * m[2] * m[7] - m[13] * m[3] * m[6];
    inv[6] = -m[0] * m[6] * m[15] + m[0] * m[7] * m[14] + m[4] * m[2] * m[15] - m[4] * m[3] * m[14] - m[12] * m[2] * m[7] + m[12] * m[3] * m[6];
    inv[10] = m[0] * m[5] * m[15] - m[0] * m[7] * m[13] - m[4] * m[1] * m[15] + m[4] * m[3] * m[13] + m[12] * m[1] * m[7] - m[12] * m[3] * m[5];
    inv[14] = -m[0] * m[5] * m[14] + m[0] * m[6] * m[13] + m[4] * m[1] * m[14] - m[4] * m[2] * m[13] - m[12] * m[1] * m[6] + m[12] * m[2] * m[5];
    inv[3] = -m[1] * m[6] * m[11] + m[1] * m[7] * m[10] + m[5] * m[2] * m[11] - m[5] * m[3] * m[10] - m[9] * m[2] * m[7] + m[9] * m[3] * m[6];
    inv[7] = m[0] * m[6] * m[11] - m[0] * m[7] * m[10] - m[4] * m[2] * m[11] + m[4] * m[3] * m[10] + m[8] * m[2] * m[7] - m[8] * m[3] * m[6];
    inv[11] = -m[0] * m[5] * m[11] + m[0] * m[7] * m[9] + m[4] * m[1] * m[11] - m[4] * m[3] * m[9] - m[8] * m[1] * m[7] + m[8] * m[3] * m[5];
    inv[15] = m[0] * m[5] * m[10] - m[0] * m[6] * m[9] - m[4] * m[1] * m[10] + m[4] * m[2] * m[9] + m[8] * m[1] * m[6] - m[8] * m[2] * m[5];
    float det = m[0] * inv[0] + m[1] * inv[4] + m[2] * inv[8] + m[3] * inv[12];
    if (det == 0.0f || !isfinite(det))
        return 0;
    float s = 1.0f / det;
    for (int i = 0; i < 16; i++)
        out->m[i] = inv[i] * s;
    return 1;
}

#ifdef __cplusplus
}
#endif

#endif /* GEO_VECMATH_H */
