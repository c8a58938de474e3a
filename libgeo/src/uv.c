/* Texture-coordinate generation (book §10.2) with the seam handling of
 * §10.2.4: detect faces that straddle the 0/2π cut, give their high-side
 * vertices duplicates with s - 1 (shared by every straddling face), and give
 * pole vertices one duplicate per face. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geo/uv.h"
#include "geo/vecmath.h"
#include "internal/alloc.h"
#include "internal/enum_names.h"
#include "internal/error.h"
#include "internal/growable.h"
#include "internal/sort.h"

#ifdef GEO_HAVE_CGAL_UV
#include "geo/cgal_uv.h"
#endif

#define PI 3.14159265358979323846
#define NONE UINT32_MAX

static const char *const map_names[] = {[GEO_UV_PLANAR] = "planar", [GEO_UV_CYLINDRICAL] = "cylindrical",
                                        [GEO_UV_SPHERICAL] = "spherical", [GEO_UV_BOX] = "box",
                                        [GEO_UV_LSCM] = "lscm"};

const char *geo_uv_map_name(geo_uv_map map)
{
    return geo_enum_name(map_names, GEO_COUNT_OF(map_names), (int)map);
}

geo_status geo_uv_map_from_name(const char *name, geo_uv_map *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(map_names, GEO_COUNT_OF(map_names), "map", name, &value);
    if (!s)
        *out = (geo_uv_map)value;
    return s;
}

geo_uv_options geo_uv_options_default(void)
{
    geo_uv_options o;
    memset(&o, 0, sizeof o);
    return o;
}

/* An orthonormal frame: e1, e2 span the projection plane, axis is the pole. */
typedef struct frame {
    double center[3], e1[3], e2[3], axis[3];
} frame;

/* Change of basis (§10.2.1): the axis and two perpendicular directions. For
 * the default +z axis this is the identity, so the book's formulas apply
 * literally: s from atan2(y, x), t from z. */
static geo_status make_frame(const geo_mesh *mesh, const geo_uv_options *o, frame *f)
{
    memset(f, 0, sizeof *f);
    double a[3] = {o->axis[0], o->axis[1], o->axis[2]};
    double len = geo_d3_length(a);
    if (!isfinite(len))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "uv: the axis must be finite");
    if (len == 0) {
        a[0] = 0, a[1] = 0, a[2] = 1;
    }
    geo_d3_normalize(a);
    /* e1: the world axis least aligned with the pole, made perpendicular. */
    double ref[3] = {0, 0, 0};
    int k = fabs(a[0]) <= fabs(a[1]) && fabs(a[0]) <= fabs(a[2]) ? 0 : (fabs(a[1]) <= fabs(a[2]) ? 1 : 2);
    ref[k] = 1;
    if (a[2] == 1 || a[2] == -1) { /* the book's frame for ±z */
        ref[0] = 1, ref[1] = 0, ref[2] = 0;
    }
    double d = geo_d3_dot(ref, a);
    for (int i = 0; i < 3; i++)
        f->e1[i] = ref[i] - d * a[i];
    geo_d3_normalize(f->e1);
    geo_d3_cross(a, f->e1, f->e2);
    memcpy(f->axis, a, sizeof a);
    if (o->has_center) {
        for (int i = 0; i < 3; i++) {
            if (!isfinite(o->center[i]))
                return geo_fail(GEO_ERR_INVALID_ARGUMENT, "uv: the centre must be finite");
            f->center[i] = o->center[i];
        }
    } else {
        geo_bounds b;
        geo_mesh_bounds(mesh, &b);
        for (int i = 0; i < 3; i++)
            f->center[i] = 0.5 * ((double)b.min[i] + b.max[i]);
    }
    return GEO_OK;
}

static void to_frame(const frame *f, const float *p, double out[3])
{
    double d[3] = {p[0] - f->center[0], p[1] - f->center[1], p[2] - f->center[2]};
    out[0] = geo_d3_dot(d, f->e1);
    out[1] = geo_d3_dot(d, f->e2);
    out[2] = geo_d3_dot(d, f->axis);
}

/* Within this distance of the axis a point counts as on it: a millionth of
 * the mesh's size, where the angle about the axis is noise, not geometry. */
static double axis_epsilon(const geo_mesh *m, const frame *f)
{
    double rmax = 0;
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        double q[3];
        to_frame(f, m->positions + (size_t)v * 3, q);
        rmax = fmax(rmax, geo_d3_length(q));
    }
    return 1e-6 * (rmax > 0 ? rmax : 1);
}

/* ---- vertex duplication ------------------------------------------------ */

/* A copy of vertex v (all attributes) appended to the mesh. */
static geo_status duplicate_vertex(geo_mesh *m, uint32_t v, uint32_t *out)
{
    uint32_t n;
    geo_status s = geo_mesh_add_vertices(m, 1, &n);
    if (s)
        return s;
    memcpy(m->positions + (size_t)n * 3, m->positions + (size_t)v * 3, 12);
    if (m->normals)
        memcpy(m->normals + (size_t)n * 3, m->normals + (size_t)v * 3, 12);
    if (m->uvs)
        memcpy(m->uvs + (size_t)n * 2, m->uvs + (size_t)v * 2, 8);
    if (m->colors)
        memcpy(m->colors + (size_t)n * 4, m->colors + (size_t)v * 4, 16);
    if (m->vertex_origin)
        m->vertex_origin[n] = m->vertex_origin[v];
    *out = n;
    return GEO_OK;
}

/* ---- angle maps (cylindrical, spherical) ------------------------------- */

/* Raw (s, t) of every vertex, and which vertices lie on the axis. */
static geo_status angle_coordinates(geo_mesh *m, const frame *f, bool spherical, uint8_t *pole,
                                    uint32_t *pole_count)
{
    uint32_t n = m->vertex_count;
    double zmin = INFINITY, zmax = -INFINITY;
    for (uint32_t v = 0; v < n; v++) {
        double q[3];
        to_frame(f, m->positions + (size_t)v * 3, q);
        zmin = fmin(zmin, q[2]);
        zmax = fmax(zmax, q[2]);
    }
    double eps = axis_epsilon(m, f);
    *pole_count = 0;
    for (uint32_t v = 0; v < n; v++) {
        double q[3];
        to_frame(f, m->positions + (size_t)v * 3, q);
        double r = sqrt(q[0] * q[0] + q[1] * q[1]);
        pole[v] = r <= eps;
        *pole_count += pole[v];
        /* atan2 in (-π, π]: the cut lies along -e1 (−x for the default axis). */
        double theta = pole[v] ? 0 : atan2(q[1], q[0]);
        double s = (theta + PI) / (2 * PI), t;
        if (spherical) {
            double radius = sqrt(r * r + q[2] * q[2]);
            double phi = radius > eps ? asin(fmax(-1.0, fmin(1.0, q[2] / radius))) : 0;
            t = phi / PI + 0.5;
        } else {
            t = zmax > zmin ? (q[2] - zmin) / (zmax - zmin) : 0.5;
        }
        m->uvs[(size_t)v * 2 + 0] = (float)s;
        m->uvs[(size_t)v * 2 + 1] = (float)t;
    }
    return GEO_OK;
}

/* §10.2.4: faces whose corners map to both sides of the cut get their
 * high-side corners (s > 1/2) replaced by shared duplicates at s - 1; pole
 * corners get a duplicate per face at the mean s of the other corners. */
static geo_status fix_seams_and_poles(geo_mesh *m, const uint8_t *pole, geo_uv_stats *st)
{
    const geo_allocator *al = m->allocator;
    uint32_t n0 = m->vertex_count;
    uint32_t *shifted = geo_alloc(al, (size_t)n0 * sizeof *shifted); /* the placeholder array of §10.2.4 */
    uint8_t *pole_used = geo_alloc(al, n0);
    if (!shifted || !pole_used) {
        geo_free(al, shifted, (size_t)n0 * sizeof *shifted);
        geo_free(al, pole_used, n0);
        return geo_fail_oom();
    }
    memset(pole_used, 0, n0);
    for (uint32_t v = 0; v < n0; v++)
        shifted[v] = NONE;
    geo_status s = GEO_OK;
    for (uint32_t f = 0; f < m->face_count && !s; f++) {
        uint32_t b = m->face_offsets[f], e = m->face_offsets[f + 1];
        float lo = INFINITY, hi = -INFINITY;
        for (uint32_t i = b; i < e; i++) {
            uint32_t v = m->indices[i];
            if (v < n0 && pole[v])
                continue;
            float u = m->uvs[(size_t)v * 2];
            lo = fminf(lo, u);
            hi = fmaxf(hi, u);
        }
        if (hi - lo > 0.5f) {
            st->seam_faces++;
            for (uint32_t i = b; i < e && !s; i++) {
                uint32_t v = m->indices[i];
                if (pole[v] || m->uvs[(size_t)v * 2] <= 0.5f)
                    continue;
                if (shifted[v] == NONE) {
                    s = duplicate_vertex(m, v, &shifted[v]);
                    if (s)
                        break;
                    m->uvs[(size_t)shifted[v] * 2] -= 1.0f;
                    st->seam_vertices++;
                }
                m->indices[i] = shifted[v];
            }
        }
        /* Poles: the mean s of the face's other (already unwrapped) corners. */
        double sum = 0;
        uint32_t count = 0, poles = 0;
        for (uint32_t i = b; i < e; i++) {
            uint32_t v = m->indices[i];
            if (v < n0 && pole[v]) {
                poles++;
                continue;
            }
            sum += m->uvs[(size_t)v * 2];
            count++;
        }
        for (uint32_t i = b; i < e && poles && !s; i++) {
            uint32_t v = m->indices[i];
            if (!(v < n0 && pole[v]))
                continue;
            /* The first face at a pole keeps the vertex itself, so no
             * placeholder is left unused. */
            uint32_t d = v;
            if (pole_used[v])
                s = duplicate_vertex(m, v, &d);
            pole_used[v] = 1;
            if (!s) {
                m->uvs[(size_t)d * 2] = count ? (float)(sum / count) : 0.5f;
                m->indices[i] = d;
            }
        }
    }
    geo_free(al, shifted, (size_t)n0 * sizeof *shifted);
    geo_free(al, pole_used, n0);
    return s;
}

/* ---- faces the axis passes through ------------------------------------- */

/* The axis is a line of poles. Where it passes through a face's interior or
 * through an edge, the face has corners on both sides of the pole and no
 * unwrapping gives it a span under half the texture. Such a face is split
 * around the point where the axis meets it: a new vertex on the axis —
 * shared by both faces of a pierced edge, so the mesh stays watertight —
 * which is then a pole like any other. The surface itself does not change. */

typedef struct edge_split {
    uint64_t edge;
    double t; /* from the lower to the higher vertex index */
    uint32_t vertex;
} edge_split;

static uint64_t edge_key(uint32_t a, uint32_t b)
{
    return a < b ? ((uint64_t)a << 32) | b : ((uint64_t)b << 32) | a;
}

static int compare_splits(const void *x, const void *y)
{
    uint64_t a = ((const edge_split *)x)->edge, b = ((const edge_split *)y)->edge;
    return (a > b) - (a < b);
}

static const edge_split *find_split(const edge_split *splits, size_t count, uint32_t a, uint32_t b)
{
    edge_split key = {edge_key(a, b), 0, 0};
    return count ? bsearch(&key, splits, count, sizeof key, compare_splits) : NULL;
}

static void across_axis(const geo_mesh *m, const frame *f, uint32_t v, double out[2])
{
    double q[3];
    to_frame(f, m->positions + (size_t)v * 3, q);
    out[0] = q[0];
    out[1] = q[1];
}

/* Where segment a→b passes within eps of the axis strictly between its
 * ends, the parameter of that point; else -1 (ends on the axis are poles). */
static double axis_crossing(const double a[2], const double b[2], double eps)
{
    if (a[0] * a[0] + a[1] * a[1] <= eps * eps || b[0] * b[0] + b[1] * b[1] <= eps * eps)
        return -1;
    double dx = b[0] - a[0], dy = b[1] - a[1], len2 = dx * dx + dy * dy;
    if (len2 == 0)
        return -1;
    double t = -(a[0] * dx + a[1] * dy) / len2;
    if (t <= 0 || t >= 1)
        return -1;
    double px = a[0] + t * dx, py = a[1] + t * dy;
    return px * px + py * py <= eps * eps ? t : -1;
}

/* True when the corners wind once around the axis (no corner on it). */
static bool encircles_axis(const geo_mesh *m, const frame *f, const uint32_t *c, uint32_t n, double eps)
{
    double turn = 0, prev = 0;
    for (uint32_t i = 0; i <= n; i++) {
        double q[2];
        across_axis(m, f, c[i < n ? i : 0], q);
        if (q[0] * q[0] + q[1] * q[1] <= eps * eps)
            return false;
        double a = atan2(q[1], q[0]);
        if (i > 0) {
            double d = a - prev;
            turn += d > PI ? d - 2 * PI : (d < -PI ? d + 2 * PI : d);
        }
        prev = a;
    }
    return fabs(turn) > PI;
}

/* Appends a vertex at `position` whose other attributes blend `count`
 * vertices with `weights`; it has no source position (vertex_origin UINT32_MAX). */
static geo_status add_blended_vertex(geo_mesh *m, const double position[3], const uint32_t *from,
                                     const double *weights, uint32_t count, uint32_t *out)
{
    uint32_t p;
    geo_status s = geo_mesh_add_vertices(m, 1, &p);
    if (s)
        return s;
    for (int k = 0; k < 3; k++)
        m->positions[(size_t)p * 3 + k] = (float)position[k];
    double normal[3] = {0, 0, 0}, color[4] = {0, 0, 0, 0};
    for (uint32_t i = 0; i < count; i++) {
        for (int k = 0; k < 3 && m->normals; k++)
            normal[k] += weights[i] * m->normals[(size_t)from[i] * 3 + k];
        for (int k = 0; k < 4 && m->colors; k++)
            color[k] += weights[i] * m->colors[(size_t)from[i] * 4 + k];
    }
    if (m->normals) {
        double len = geo_d3_length(normal);
        for (int k = 0; k < 3; k++)
            m->normals[(size_t)p * 3 + k] = len > 0 ? (float)(normal[k] / len) : 0.0f;
    }
    for (int k = 0; k < 4 && m->colors; k++)
        m->colors[(size_t)p * 4 + k] = (float)color[k];
    if (m->vertex_origin)
        m->vertex_origin[p] = UINT32_MAX;
    *out = p;
    return GEO_OK;
}

/* The point where the axis meets the plane of a face (Newell's normal). */
static geo_status add_pierce_point(geo_mesh *m, const frame *fr, const uint32_t *c, uint32_t n, uint32_t *out)
{
    double nrm[3] = {0, 0, 0}, centroid[3] = {0, 0, 0};
    double w[64];
    for (uint32_t i = 0; i < n; i++) {
        const float *a = m->positions + (size_t)c[i] * 3, *b = m->positions + (size_t)c[(i + 1) % n] * 3;
        nrm[0] += ((double)a[1] - b[1]) * ((double)a[2] + b[2]);
        nrm[1] += ((double)a[2] - b[2]) * ((double)a[0] + b[0]);
        nrm[2] += ((double)a[0] - b[0]) * ((double)a[1] + b[1]);
        for (int k = 0; k < 3; k++)
            centroid[k] += (double)a[k] / n;
    }
    double denom = geo_d3_dot(nrm, fr->axis), t = 0;
    if (denom != 0)
        t = (nrm[0] * (centroid[0] - fr->center[0]) + nrm[1] * (centroid[1] - fr->center[1]) +
             nrm[2] * (centroid[2] - fr->center[2])) / denom;
    double position[3];
    for (int k = 0; k < 3; k++)
        position[k] = fr->center[k] + t * fr->axis[k];
    uint32_t count = n < 64 ? n : 64; /* attributes: the mean of (up to 64) corners */
    for (uint32_t i = 0; i < count; i++)
        w[i] = 1.0 / count;
    return add_blended_vertex(m, position, c, w, count, out);
}

/* Finds every edge the axis passes through, in canonical direction, and
 * adds its split vertex. */
static geo_status split_edges_on_axis(geo_mesh *m, const frame *fr, double eps, edge_split **out, size_t *count,
                                      size_t *capacity)
{
    edge_split *splits = NULL;
    size_t n = 0, cap = 0;
    uint32_t nf = m->face_count;
    for (uint32_t f = 0; f < nf; f++)
        for (uint32_t i = m->face_offsets[f]; i < m->face_offsets[f + 1]; i++) {
            uint32_t a = m->indices[i];
            uint32_t b = m->indices[i + 1 < m->face_offsets[f + 1] ? i + 1 : m->face_offsets[f]];
            uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
            double pa[2], pb[2];
            across_axis(m, fr, lo, pa);
            across_axis(m, fr, hi, pb);
            double t = axis_crossing(pa, pb, eps);
            if (t < 0)
                continue;
            if (!geo_grow(m->allocator, (void **)&splits, &cap, n + 1, sizeof *splits, 16)) {
                geo_free(m->allocator, splits, cap * sizeof *splits);
                return geo_fail_oom();
            }
            splits[n].edge = edge_key(lo, hi);
            splits[n].t = t;
            n++;
        }
    geo_sort(splits, n, sizeof *splits, compare_splits);
    size_t unique = 0;
    for (size_t i = 0; i < n; i++)
        if (unique == 0 || splits[unique - 1].edge != splits[i].edge)
            splits[unique++] = splits[i];
    geo_status s = GEO_OK;
    for (size_t i = 0; i < unique && !s; i++) {
        uint32_t ends[2] = {(uint32_t)(splits[i].edge >> 32), (uint32_t)splits[i].edge};
        double w[2] = {1 - splits[i].t, splits[i].t}, position[3];
        for (int k = 0; k < 3; k++)
            position[k] = w[0] * m->positions[(size_t)ends[0] * 3 + k] + w[1] * m->positions[(size_t)ends[1] * 3 + k];
        s = add_blended_vertex(m, position, ends, w, 2, &splits[i].vertex);
    }
    *out = splits;
    *count = unique;
    *capacity = cap;
    return s;
}

static geo_status split_faces_on_axis(geo_mesh *m, const frame *fr, geo_uv_stats *st)
{
    double eps = axis_epsilon(m, fr);
    uint32_t nf = m->face_count, v0 = m->vertex_count;
    const geo_allocator *al = m->allocator;
    edge_split *splits = NULL;
    size_t split_count = 0, split_capacity = 0;
    geo_status s = split_edges_on_axis(m, fr, eps, &splits, &split_count, &split_capacity);
    uint32_t pierced = 0;
    for (uint32_t f = 0; f < nf && !s && !split_count; f++)
        pierced += encircles_axis(m, fr, m->indices + m->face_offsets[f],
                                  m->face_offsets[f + 1] - m->face_offsets[f], eps);
    if (s || (!split_count && !pierced)) {
        geo_free(al, splits, split_capacity * sizeof *splits);
        return s;
    }
    size_t ni = m->face_offsets[nf];
    uint32_t max_corners = 0;
    for (uint32_t f = 0; f < nf; f++)
        if (m->face_offsets[f + 1] - m->face_offsets[f] > max_corners)
            max_corners = m->face_offsets[f + 1] - m->face_offsets[f];
    const size_t face_bytes = (size_t)nf * 4, ring_bytes = (size_t)max_corners * 2 * 4;
    const bool has_materials = m->face_materials, has_smoothing = m->face_smoothing;
    uint32_t *offsets = geo_alloc(al, face_bytes + 4);
    uint32_t *indices = geo_alloc(al, ni * 4);
    uint32_t *ring = geo_alloc(al, ring_bytes);
    uint32_t *materials = has_materials ? geo_alloc(al, face_bytes) : NULL;
    uint32_t *smoothing = has_smoothing ? geo_alloc(al, face_bytes) : NULL;
    uint32_t *new_first = geo_alloc(al, face_bytes + 4);
    if (!offsets || !indices || !ring || !new_first || (m->face_materials && !materials) ||
        (m->face_smoothing && !smoothing)) {
        s = geo_fail_oom();
        goto done;
    }
    memcpy(offsets, m->face_offsets, ((size_t)nf + 1) * sizeof *offsets);
    memcpy(indices, m->indices, ni * sizeof *indices);
    if (materials)
        memcpy(materials, m->face_materials, (size_t)nf * sizeof *materials);
    if (smoothing)
        memcpy(smoothing, m->face_smoothing, (size_t)nf * sizeof *smoothing);

    /* Rebuild the face list in order, so groups keep contiguous ranges. */
    m->face_count = 0;
    pierced = 0;
    for (uint32_t f = 0; f < nf && !s; f++) {
        new_first[f] = m->face_count;
        const uint32_t *c = indices + offsets[f];
        uint32_t n = offsets[f + 1] - offsets[f], len = 0, first_split = UINT32_MAX;
        for (uint32_t i = 0; i < n; i++) {
            ring[len++] = c[i];
            const edge_split *e = find_split(splits, split_count, c[i], c[(i + 1) % n]);
            if (e) {
                if (first_split == UINT32_MAX)
                    first_split = len;
                ring[len++] = e->vertex;
            }
        }
        uint32_t before = m->face_count;
        if (first_split != UINT32_MAX) {
            /* Fan from the split point over the polygon's other edges. */
            for (uint32_t k = 1; k + 1 < len && !s; k++) {
                uint32_t t[3] = {ring[first_split], ring[(first_split + k) % len], ring[(first_split + k + 1) % len]};
                s = geo_mesh_add_face(m, t, 3);
            }
            pierced++;
        } else if (encircles_axis(m, fr, c, n, eps)) {
            uint32_t p;
            s = add_pierce_point(m, fr, c, n, &p);
            for (uint32_t i = 0; i < n && !s; i++) {
                uint32_t t[3] = {p, c[i], c[(i + 1) % n]};
                s = geo_mesh_add_face(m, t, 3);
            }
            pierced++;
        } else {
            s = geo_mesh_add_face(m, c, n);
        }
        for (uint32_t g = before; g < m->face_count && !s; g++) {
            if (materials)
                m->face_materials[g] = materials[f];
            if (smoothing)
                m->face_smoothing[g] = smoothing[f];
        }
    }
    new_first[nf] = m->face_count;
    for (uint32_t g = 0; g < m->group_count && !s; g++) {
        uint32_t a = m->groups[g].first_face, z = a + m->groups[g].face_count;
        m->groups[g].first_face = new_first[a < nf ? a : nf];
        m->groups[g].face_count = new_first[z < nf ? z : nf] - m->groups[g].first_face;
    }
    st->pierced_faces = pierced;
    st->axis_points = m->vertex_count - v0;
done:
    geo_free(al, splits, split_capacity * sizeof *splits);
    geo_free(al, offsets, face_bytes + 4);
    geo_free(al, indices, ni * 4);
    geo_free(al, ring, ring_bytes);
    geo_free(al, materials, face_bytes);
    geo_free(al, smoothing, face_bytes);
    geo_free(al, new_first, face_bytes + 4);
    return s;
}

/* ---- planar and box maps ----------------------------------------------- */

static void planar_coordinates(geo_mesh *m, const frame *f)
{
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        double q[3];
        to_frame(f, m->positions + (size_t)v * 3, q);
        for (int k = 0; k < 2; k++) {
            lo[k] = fmin(lo[k], q[k]);
            hi[k] = fmax(hi[k], q[k]);
        }
    }
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        double q[3];
        to_frame(f, m->positions + (size_t)v * 3, q);
        for (int k = 0; k < 2; k++)
            m->uvs[(size_t)v * 2 + k] = (float)(hi[k] > lo[k] ? (q[k] - lo[k]) / (hi[k] - lo[k]) : 0.5);
    }
}

/* p - lo as the map has always formed it (in float), or in double where
 * float overflows (a mesh spanning more than FLT_MAX), which would give an
 * infinite texture coordinate. */
static double box_offset(float p, float lo)
{
    float d = p - lo;
    return isfinite(d) ? d : (double)p - lo;
}

/* Box map: each face goes to the atlas cell of its dominant normal direction
 * (3 columns for x, y, z; 2 rows for + and −), projected on the other two
 * axes. A vertex used by faces of several cells gets one copy per cell. */
static geo_status box_coordinates(geo_mesh *m, geo_uv_stats *st)
{
    uint32_t n0 = m->vertex_count;
    geo_bounds b;
    geo_mesh_bounds(m, &b);
    const geo_allocator *al = m->allocator;
    const size_t copy_bytes = (size_t)n0 * 6 * sizeof(uint32_t), fn_bytes = ((size_t)m->face_count * 3 + 1) * 4;
    uint32_t *copy = geo_alloc(al, copy_bytes);
    float *fn = geo_alloc(al, fn_bytes);
    if (!copy || !fn) {
        geo_free(al, copy, copy_bytes);
        geo_free(al, fn, fn_bytes);
        return geo_fail_oom();
    }
    for (size_t i = 0; i < (size_t)n0 * 6; i++)
        copy[i] = NONE;
    geo_mesh_face_normals(m, fn);
    uint8_t *used = geo_alloc(al, n0); /* whether the original slot is taken */
    geo_status s = used ? GEO_OK : geo_fail_oom();
    if (used)
        memset(used, 0, n0);
    /* A margin keeps neighbouring cells from bleeding into each other when a
     * texture is filtered. */
    const double margin = 0.02;
    for (uint32_t f = 0; f < m->face_count && !s; f++) {
        const float *nf = fn + (size_t)f * 3;
        int axis = fabsf(nf[0]) >= fabsf(nf[1]) && fabsf(nf[0]) >= fabsf(nf[2]) ? 0 : (fabsf(nf[1]) >= fabsf(nf[2]) ? 1 : 2);
        int negative = nf[axis] < 0;
        int cell = axis * 2 + negative;
        int ua = (axis + 1) % 3, va = (axis + 2) % 3;
        for (uint32_t i = m->face_offsets[f]; i < m->face_offsets[f + 1] && !s; i++) {
            uint32_t v = m->indices[i];
            uint32_t *slot = &copy[(size_t)v * 6 + cell];
            if (*slot == NONE) {
                if (!used[v]) {
                    used[v] = 1;
                    *slot = v;
                } else {
                    s = duplicate_vertex(m, v, slot);
                    if (s)
                        break;
                }
                const float *p = m->positions + (size_t)v * 3;
                double du = b.max[ua] > b.min[ua] ? box_offset(p[ua], b.min[ua]) / ((double)b.max[ua] - b.min[ua]) : 0.5;
                double dv = b.max[va] > b.min[va] ? box_offset(p[va], b.min[va]) / ((double)b.max[va] - b.min[va]) : 0.5;
                if (negative) /* seen from the negative side the u axis runs the other way */
                    du = 1 - du;
                double cu = axis / 3.0, cv = negative / 2.0;
                m->uvs[(size_t)*slot * 2 + 0] = (float)(cu + (margin + du * (1 - 2 * margin)) / 3.0);
                m->uvs[(size_t)*slot * 2 + 1] = (float)(cv + (margin + dv * (1 - 2 * margin)) / 2.0);
            }
            m->indices[i] = *slot;
        }
    }
    if (!s)
        st->seam_vertices = m->vertex_count - n0;
    geo_free(al, used, n0);
    geo_free(al, copy, copy_bytes);
    geo_free(al, fn, fn_bytes);
    return s;
}

/* ---- measurement ------------------------------------------------------- */

geo_status geo_uv_measure(const geo_mesh *m, geo_uv_stats *st)
{
    if (!m->uvs)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "uv: the mesh has no texture coordinates");
    st->max_u_span = st->max_v_span = 0;
    st->flipped_faces = st->degenerate_uv_faces = 0;
    double sum_area3 = 0, sum_area2 = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        float lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
        for (uint32_t i = m->face_offsets[f]; i < m->face_offsets[f + 1]; i++)
            for (int k = 0; k < 2; k++) {
                lo[k] = fminf(lo[k], m->uvs[(size_t)m->indices[i] * 2 + k]);
                hi[k] = fmaxf(hi[k], m->uvs[(size_t)m->indices[i] * 2 + k]);
            }
        st->max_u_span = fmax(st->max_u_span, hi[0] - lo[0]);
        st->max_v_span = fmax(st->max_v_span, hi[1] - lo[1]);
    }
    /* Sander, Snyder, Gortler, Hoppe (2001), "Texture mapping progressive
     * meshes": per triangle the Jacobian's columns Ss, St give the singular
     * values Γ ≥ γ; L2 = sqrt((Γ² + γ²) / 2), L∞ = Γ, area-weighted over the
     * surface. Two passes: totals first, so the map can be normalised to the
     * surface's total area before stretch is taken. */
    for (int pass = 0; pass < 2; pass++) {
        double l2_sum = 0, linf = 0, distortion = 0;
        double norm = pass ? sqrt(sum_area3 / sum_area2) : 1;
        for (uint32_t f = 0; f < m->face_count; f++) {
            const uint32_t *c = m->indices + m->face_offsets[f];
            uint32_t n = m->face_offsets[f + 1] - m->face_offsets[f];
            for (uint32_t i = 1; i + 1 < n; i++) {
                uint32_t t[3] = {c[0], c[i], c[i + 1]};
                double q[3][3], s[3], tt[3];
                for (int j = 0; j < 3; j++) {
                    for (int k = 0; k < 3; k++)
                        q[j][k] = m->positions[(size_t)t[j] * 3 + k];
                    s[j] = m->uvs[(size_t)t[j] * 2] * norm;
                    tt[j] = m->uvs[(size_t)t[j] * 2 + 1] * norm;
                }
                double e1[3], e2[3], cr[3];
                geo_d3_sub(q[1], q[0], e1);
                geo_d3_sub(q[2], q[0], e2);
                geo_d3_cross(e1, e2, cr);
                double area3 = 0.5 * geo_d3_length(cr);
                double area2 = 0.5 * ((s[1] - s[0]) * (tt[2] - tt[0]) - (s[2] - s[0]) * (tt[1] - tt[0]));
                if (pass == 0) {
                    sum_area3 += area3;
                    sum_area2 += fabs(area2);
                    if (area2 < 0)
                        st->flipped_faces++;
                    else if (area2 == 0)
                        st->degenerate_uv_faces++;
                    continue;
                }
                if (area3 <= 0)
                    continue;
                if (area2 == 0) {
                    linf = INFINITY;
                    continue;
                }
                double Ss[3], St[3];
                for (int k = 0; k < 3; k++) {
                    Ss[k] = (q[0][k] * (tt[1] - tt[2]) + q[1][k] * (tt[2] - tt[0]) + q[2][k] * (tt[0] - tt[1])) /
                            (2 * area2);
                    St[k] = (q[0][k] * (s[2] - s[1]) + q[1][k] * (s[0] - s[2]) + q[2][k] * (s[1] - s[0])) /
                            (2 * area2);
                }
                double a = Ss[0] * Ss[0] + Ss[1] * Ss[1] + Ss[2] * Ss[2];
                double bb = Ss[0] * St[0] + Ss[1] * St[1] + Ss[2] * St[2];
                double cc = St[0] * St[0] + St[1] * St[1] + St[2] * St[2];
                double big = sqrt(0.5 * ((a + cc) + sqrt((a - cc) * (a - cc) + 4 * bb * bb)));
                l2_sum += 0.5 * (a + cc) * area3;
                linf = fmax(linf, big);
                /* After normalisation both areas sum to the same total, so
                 * their ratio is the triangle's change of area share. */
                distortion += fabs(log(fabs(area2) / area3)) * area3;
            }
        }
        if (pass == 1) {
            st->stretch_l2 = sum_area3 > 0 ? sqrt(l2_sum / sum_area3) : 0;
            st->stretch_linf = linf;
            st->area_distortion = sum_area3 > 0 ? distortion / sum_area3 : 0;
        }
        if (pass == 0 && (sum_area3 <= 0 || sum_area2 <= 0)) {
            st->stretch_l2 = st->stretch_linf = st->area_distortion = INFINITY;
            return GEO_OK;
        }
    }
    return GEO_OK;
}

/* ---- entry point ------------------------------------------------------- */

geo_status geo_mesh_generate_uvs(geo_mesh *m, const geo_uv_options *options, geo_uv_stats *stats)
{
    geo_uv_options o = options ? *options : geo_uv_options_default();
    geo_uv_stats local;
    geo_uv_stats *st = stats ? stats : &local;
    memset(st, 0, sizeof *st);
    if (m->face_count == 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "uv: the mesh has no faces to map");
    geo_status s = geo_mesh_check(m);
    if (s)
        return s;
    for (int k = 0; k < 2; k++)
        if (!isfinite(o.scale[k]) || !isfinite(o.offset[k]))
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "uv: scale and offset must be finite");
    st->vertices_before = m->vertex_count;
    s = geo_mesh_enable_attributes(m, GEO_ATTR_UV);
    if (s)
        return s;
    frame f;
    s = make_frame(m, &o, &f);
    if (s)
        return s;

    switch (o.map) {
    case GEO_UV_PLANAR:
        planar_coordinates(m, &f);
        break;
    case GEO_UV_CYLINDRICAL:
    case GEO_UV_SPHERICAL: {
        size_t pole_bytes = m->vertex_count;
        uint8_t *pole = geo_alloc(m->allocator, pole_bytes);
        if (!pole)
            return geo_fail_oom();
        s = o.no_seams ? GEO_OK : split_faces_on_axis(m, &f, st);
        if (!s) {
            uint8_t *grown_pole = geo_realloc(m->allocator, pole, pole_bytes, m->vertex_count);
            if (!grown_pole) {
                s = geo_fail_oom();
            } else {
                pole = grown_pole;
                pole_bytes = m->vertex_count;
            }
        }
        if (!s)
            s = angle_coordinates(m, &f, o.map == GEO_UV_SPHERICAL, pole, &st->pole_vertices);
        if (!s && !o.no_seams)
            s = fix_seams_and_poles(m, pole, st);
        geo_free(m->allocator, pole, pole_bytes);
        break;
    }
    case GEO_UV_BOX:
        s = box_coordinates(m, st);
        break;
    case GEO_UV_LSCM:
#ifdef GEO_HAVE_CGAL_UV
        s = geo_cgal_uv_lscm(m);
#else
        s = geo_fail(GEO_ERR_UNSUPPORTED, "uv: LSCM needs libgeo built with CGAL");
#endif
        break;
    default:
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "uv: unknown map %d", (int)o.map);
    }
    if (s)
        return s;
    st->vertices_after = m->vertex_count;
    st->duplicated_vertices = m->vertex_count - st->vertices_before - st->axis_points;
    s = geo_uv_measure(m, st);
    if (s)
        return s;
    float scale[2] = {o.scale[0] != 0 ? o.scale[0] : 1, o.scale[1] != 0 ? o.scale[1] : 1};
    if (scale[0] != 1 || scale[1] != 1 || o.offset[0] != 0 || o.offset[1] != 0)
        for (uint32_t v = 0; v < m->vertex_count; v++)
            for (int k = 0; k < 2; k++)
                m->uvs[(size_t)v * 2 + k] = m->uvs[(size_t)v * 2 + k] * scale[k] + o.offset[k];
    return GEO_OK;
}
