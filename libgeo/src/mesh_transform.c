/* geo_mesh rewrites in place: fan triangulation, winding flip, affine and
 * projective transforms. */
#include <float.h>
#include <math.h>

#include "geo/mesh.h"
#include "internal/alloc.h"
#include "internal/error.h"

geo_status geo_mesh_triangulate_fan(geo_mesh *m)
{
    geo_status s = geo_mesh_check(m);
    if (s)
        return s;
    if (geo_mesh_is_triangles(m))
        return GEO_OK;
    const geo_allocator *a = m->allocator;
    const uint32_t nf = m->face_count;
    uint64_t nt = geo_mesh_triangle_count(m);
    if (nt * 3 > UINT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "triangulate: %llu triangles exceed the 32-bit index limit",
                        (unsigned long long)nt);
    uint32_t t = (uint32_t)nt;
    uint32_t *indices = geo_alloc(a, (size_t)t * 12);
    uint32_t *offsets = geo_alloc(a, ((size_t)t + 1) * 4);
    uint32_t *materials = m->face_materials ? geo_alloc(a, (size_t)t * 4) : NULL;
    uint32_t *smoothing = m->face_smoothing ? geo_alloc(a, (size_t)t * 4) : NULL;
    uint32_t *first_triangle = m->group_count ? geo_alloc_array(a, (uint64_t)nf + 1, 4) : NULL;
    if (!indices || !offsets || (m->face_materials && !materials) || (m->face_smoothing && !smoothing) ||
        (m->group_count && !first_triangle)) {
        geo_free(a, indices, (size_t)t * 12);
        geo_free(a, offsets, ((size_t)t + 1) * 4);
        geo_free(a, materials, (size_t)t * 4);
        geo_free(a, smoothing, (size_t)t * 4);
        geo_free_array(a, first_triangle, (uint64_t)nf + 1, 4);
        return geo_fail_oom();
    }
    /* §4.13: polygon v1..vn becomes triangles (v1, v_i+1, v_i+2). */
    uint32_t out = 0;
    for (uint32_t f = 0; f < nf; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t n = geo_mesh_face_size(m, f);
        if (first_triangle)
            first_triangle[f] = out;
        for (uint32_t i = 1; i + 1 < n; i++, out++) {
            indices[(size_t)out * 3 + 0] = c[0];
            indices[(size_t)out * 3 + 1] = c[i];
            indices[(size_t)out * 3 + 2] = c[i + 1];
            offsets[out] = out * 3;
            if (materials)
                materials[out] = m->face_materials[f];
            if (smoothing)
                smoothing[out] = m->face_smoothing[f];
        }
    }
    offsets[t] = t * 3;
    if (first_triangle) {
        first_triangle[nf] = t;
        for (uint32_t g = 0; g < m->group_count; g++) {
            geo_group *gr = &m->groups[g];
            uint32_t b = gr->first_face < nf ? gr->first_face : nf;
            uint64_t end = (uint64_t)gr->first_face + gr->face_count;
            uint32_t e = end < nf ? (uint32_t)end : nf;
            gr->first_face = first_triangle[b];
            gr->face_count = first_triangle[e] - first_triangle[b];
        }
        geo_free_array(a, first_triangle, (uint64_t)nf + 1, 4);
    }
    geo_free(a, m->indices, (size_t)m->index_capacity * 4);
    geo_free(a, m->face_offsets, ((size_t)m->face_capacity + 1) * 4);
    geo_free(a, m->face_materials, (size_t)m->face_capacity * 4);
    geo_free(a, m->face_smoothing, (size_t)m->face_capacity * 4);
    m->indices = indices;
    m->face_offsets = offsets;
    m->face_materials = materials;
    m->face_smoothing = smoothing;
    m->face_count = t;
    m->face_capacity = t;
    m->index_capacity = t * 3;
    return GEO_OK;
}

static void reverse_winding(geo_mesh *m)
{
    /* The first corner stays first so the fan apex (§4.13) is unchanged. */
    for (uint32_t f = 0; f < m->face_count; f++) {
        uint32_t *c = m->indices + m->face_offsets[f];
        uint32_t n = geo_mesh_face_size(m, f);
        for (uint32_t i = 1, j = n - 1; i < j; i++, j--) {
            uint32_t t = c[i];
            c[i] = c[j];
            c[j] = t;
        }
    }
}

void geo_mesh_flip(geo_mesh *m)
{
    reverse_winding(m);
    if (m->normals)
        for (size_t i = 0; i < (size_t)m->vertex_count * 3; i++)
            m->normals[i] = -m->normals[i];
}

static inline void transform_point(const double *t, bool projective, const float *p, double *out)
{
    double x = p[0], y = p[1], z = p[2];
    out[0] = t[0] * x + t[4] * y + t[8] * z + t[12];
    out[1] = t[1] * x + t[5] * y + t[9] * z + t[13];
    out[2] = t[2] * x + t[6] * y + t[10] * z + t[14];
    if (projective) {
        double w = t[3] * x + t[7] * y + t[11] * z + t[15];
        out[0] /= w;
        out[1] /= w;
        out[2] /= w;
    }
}

geo_status geo_mesh_transform(geo_mesh *m, const float matrix[16])
{
    geo_status s = geo_mesh_check(m);
    if (s)
        return s;
    double t[16];
    for (int i = 0; i < 16; i++) {
        if (!isfinite(matrix[i]))
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "transform: matrix element %d is not finite", i);
        t[i] = matrix[i];
    }
    bool projective = t[3] != 0 || t[7] != 0 || t[11] != 0 || t[15] != 1;
    /* Check every result first so a failure leaves the mesh untouched. */
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        double q[3];
        transform_point(t, projective, m->positions + (size_t)v * 3, q);
        for (int k = 0; k < 3; k++)
            if (!(fabs(q[k]) <= FLT_MAX))
                return geo_fail(GEO_ERR_INVALID_ARGUMENT,
                                "transform: vertex %u maps outside the float range (or to infinity)", v);
    }
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        double q[3];
        transform_point(t, projective, m->positions + (size_t)v * 3, q);
        for (int k = 0; k < 3; k++)
            m->positions[(size_t)v * 3 + k] = (float)q[k];
    }

    /* §7.11: normals go through the inverse transpose of the linear part,
     * (R^-1)^T = cofactor(R) / det(R). Only the direction matters, so the
     * cofactor matrix times the sign of det serves, and stays defined for a
     * singular matrix (flattening), where it gives the flattened normal. */
    double r[3][3]; /* r[row][col] */
    for (int row = 0; row < 3; row++)
        for (int col = 0; col < 3; col++)
            r[row][col] = t[col * 4 + row];
    double cof[3][3];
    for (int row = 0; row < 3; row++)
        for (int col = 0; col < 3; col++) {
            int r1 = (row + 1) % 3, r2 = (row + 2) % 3, c1 = (col + 1) % 3, c2 = (col + 2) % 3;
            cof[row][col] = r[r1][c1] * r[r2][c2] - r[r1][c2] * r[r2][c1];
        }
    double det = r[0][0] * cof[0][0] + r[0][1] * cof[0][1] + r[0][2] * cof[0][2];
    double sign = det < 0 ? -1.0 : 1.0;
    if (m->normals)
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            float *n = m->normals + (size_t)v * 3;
            double q[3], len2 = 0;
            for (int k = 0; k < 3; k++) {
                q[k] = sign * (cof[k][0] * n[0] + cof[k][1] * n[1] + cof[k][2] * n[2]);
                len2 += q[k] * q[k];
            }
            double inv = len2 > 0 && isfinite(len2) ? 1.0 / sqrt(len2) : 0.0;
            for (int k = 0; k < 3; k++)
                n[k] = (float)(q[k] * inv);
        }
    /* A mirror turns counter-clockwise faces clockwise; re-wind so they keep
     * facing out. */
    if (det < 0)
        reverse_winding(m);
    return GEO_OK;
}
