/* Texture-coordinate generation (book §10.2) with the seam handling of
 * §10.2.4: detect faces that straddle the 0/2π cut, give their high-side
 * vertices duplicates with s - 1 (shared by every straddling face), and give
 * pole vertices one duplicate per face. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geo/uv.h"
#include "internal/error.h"

#ifdef GEO_HAVE_CGAL_UV
#include "geo/cgal_uv.h"
#endif

#define PI 3.14159265358979323846
#define NONE UINT32_MAX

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

static void normalize3(double v[3])
{
    double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; k++)
        v[k] /= len;
}

static void cross3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* Change of basis (§10.2.1): the axis and two perpendicular directions. For
 * the default +z axis this is the identity, so the book's formulas apply
 * literally: s from atan2(y, x), t from z. */
static geo_status make_frame(const geo_mesh *mesh, const geo_uv_options *o, frame *f)
{
    memset(f, 0, sizeof *f);
    double a[3] = {o->axis[0], o->axis[1], o->axis[2]};
    double len = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (!isfinite(len))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "uv: the axis must be finite");
    if (len == 0) {
        a[0] = 0, a[1] = 0, a[2] = 1;
    }
    normalize3(a);
    /* e1: the world axis least aligned with the pole, made perpendicular. */
    double ref[3] = {0, 0, 0};
    int k = fabs(a[0]) <= fabs(a[1]) && fabs(a[0]) <= fabs(a[2]) ? 0 : (fabs(a[1]) <= fabs(a[2]) ? 1 : 2);
    ref[k] = 1;
    if (a[2] == 1 || a[2] == -1) { /* the book's frame for ±z */
        ref[0] = 1, ref[1] = 0, ref[2] = 0;
    }
    double d = ref[0] * a[0] + ref[1] * a[1] + ref[2] * a[2];
    for (int i = 0; i < 3; i++)
        f->e1[i] = ref[i] - d * a[i];
    normalize3(f->e1);
    cross3(a, f->e1, f->e2);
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
    out[0] = d[0] * f->e1[0] + d[1] * f->e1[1] + d[2] * f->e1[2];
    out[1] = d[0] * f->e2[0] + d[1] * f->e2[1] + d[2] * f->e2[2];
    out[2] = d[0] * f->axis[0] + d[1] * f->axis[1] + d[2] * f->axis[2];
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
    double zmin = INFINITY, zmax = -INFINITY, rmax = 0;
    for (uint32_t v = 0; v < n; v++) {
        double q[3];
        to_frame(f, m->positions + (size_t)v * 3, q);
        zmin = fmin(zmin, q[2]);
        zmax = fmax(zmax, q[2]);
        rmax = fmax(rmax, sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]));
    }
    /* On the axis means within a millionth of the mesh's size: the angle of
     * such a point is noise, not geometry. */
    double eps = 1e-6 * (rmax > 0 ? rmax : 1);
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
    uint32_t n0 = m->vertex_count;
    uint32_t *shifted = malloc((size_t)n0 * sizeof *shifted); /* the placeholder array of §10.2.4 */
    if (!shifted)
        return geo_fail_oom();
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
            uint32_t d;
            s = duplicate_vertex(m, v, &d);
            if (!s) {
                m->uvs[(size_t)d * 2] = count ? (float)(sum / count) : 0.5f;
                m->indices[i] = d;
            }
        }
    }
    free(shifted);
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

/* Box map: each face goes to the atlas cell of its dominant normal direction
 * (3 columns for x, y, z; 2 rows for + and −), projected on the other two
 * axes. A vertex used by faces of several cells gets one copy per cell. */
static geo_status box_coordinates(geo_mesh *m, geo_uv_stats *st)
{
    uint32_t n0 = m->vertex_count;
    geo_bounds b;
    geo_mesh_bounds(m, &b);
    uint32_t *copy = malloc((size_t)n0 * 6 * sizeof *copy);
    float *fn = malloc(((size_t)m->face_count * 3 + 1) * sizeof *fn);
    if (!copy || !fn) {
        free(copy);
        free(fn);
        return geo_fail_oom();
    }
    for (size_t i = 0; i < (size_t)n0 * 6; i++)
        copy[i] = NONE;
    geo_mesh_face_normals(m, fn);
    uint8_t *used = calloc(n0 ? n0 : 1, 1); /* whether the original slot is taken */
    geo_status s = used ? GEO_OK : geo_fail_oom();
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
                double du = b.max[ua] > b.min[ua] ? (p[ua] - b.min[ua]) / ((double)b.max[ua] - b.min[ua]) : 0.5;
                double dv = b.max[va] > b.min[va] ? (p[va] - b.min[va]) / ((double)b.max[va] - b.min[va]) : 0.5;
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
    free(used);
    free(copy);
    free(fn);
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
                for (int k = 0; k < 3; k++) {
                    e1[k] = q[1][k] - q[0][k];
                    e2[k] = q[2][k] - q[0][k];
                }
                cross3(e1, e2, cr);
                double area3 = 0.5 * sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]);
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
        uint8_t *pole = malloc(m->vertex_count ? m->vertex_count : 1);
        if (!pole)
            return geo_fail_oom();
        s = angle_coordinates(m, &f, o.map == GEO_UV_SPHERICAL, pole, &st->pole_vertices);
        if (!s && !o.no_seams)
            s = fix_seams_and_poles(m, pole, st);
        free(pole);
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
    uint32_t grown = m->vertex_count;
    /* Vertices whose every use moved to a duplicate (poles) are the unused
     * placeholders the book drops. */
    s = geo_mesh_remove_unreferenced(m, NULL);
    if (s)
        return s;
    st->vertices_after = m->vertex_count;
    st->duplicated_vertices = grown - st->vertices_before;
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
