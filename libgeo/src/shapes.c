/* Shapes: the quadrics of book §8.5 (sphere, ellipsoid, torus, cone,
 * cylinder) sampled from their parametric forms, plus the icosphere, box and
 * plane grid.
 *
 * Every shape is first generated in its seam layout (vertices duplicated
 * along UV seams and creases, each with its exact analytic normal). The
 * duplicates are computed from the same parameter indices, so their
 * positions are bit-identical; the default, watertight layout is then made
 * by welding equal positions and averaging their normals.
 */
#include <assert.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geo/shapes.h"
#include "geo/vecmath.h"
#include "internal/alloc.h"
#include "internal/enum_names.h"
#include "internal/error.h"
#include "internal/growable.h"
#include "internal/hash_table.h"

#define PI 3.14159265358979323846

static const char *const kind_names[GEO_SHAPE_KIND_COUNT] = {
    "sphere", "icosphere", "ellipsoid", "torus", "cone", "cylinder", "box", "grid"};

const char *geo_shape_kind_name(geo_shape_kind kind)
{
    return (unsigned)kind < GEO_SHAPE_KIND_COUNT ? kind_names[kind] : "unknown";
}

geo_status geo_shape_kind_from_name(const char *name, geo_shape_kind *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(kind_names, GEO_SHAPE_KIND_COUNT, "shape", name, &value);
    if (!s)
        *out = (geo_shape_kind)value;
    return s;
}

geo_shape_options geo_shape_options_default(void)
{
    geo_shape_options o;
    memset(&o, 0, sizeof o);
    return o;
}

bool geo_shape_is_closed(geo_shape_kind kind, const geo_shape_options *options)
{
    if (kind == GEO_SHAPE_GRID)
        return false;
    if ((kind == GEO_SHAPE_CONE || kind == GEO_SHAPE_CYLINDER) && options && options->no_caps)
        return false;
    return (unsigned)kind < GEO_SHAPE_KIND_COUNT;
}

/* ---- parameters -------------------------------------------------------- */

/* The options with defaults filled in and ranges checked. */
typedef struct shape_params {
    geo_shape_kind kind;
    uint32_t nu, nv;   /* segments, rings */
    uint32_t level;
    double radii[3];   /* sphere: all equal to the radius */
    double major, minor, height;
    double size[3];
    bool seams, caps;
    uint64_t vertices, faces; /* in the seam layout (icosphere: before seam copies) */
    uint64_t distinct;        /* distinct positions: the vertices of the welded layout */
    uint64_t max_vertices;
} shape_params;

static geo_status check_length(const char *shape, const char *name, float value, double fallback,
                               double *out)
{
    if (value == 0.0f) {
        *out = fallback;
        return GEO_OK;
    }
    if (!isfinite(value) || value < 0.0f)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: %s must be a finite positive number, got %g", shape,
                        name, (double)value);
    *out = value;
    return GEO_OK;
}

static geo_status check_count(const char *shape, const char *name, uint32_t value, uint32_t fallback,
                              uint32_t min, uint32_t *out)
{
    uint32_t v = value ? value : fallback;
    if (v < min)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: %s must be at least %u, got %u", shape, name, min, v);
    if (v > GEO_SHAPE_MAX_SEGMENTS)
        return geo_fail(GEO_ERR_LIMIT, "%s: %s %u exceeds the limit of %u", shape, name, v,
                        GEO_SHAPE_MAX_SEGMENTS);
    *out = v;
    return GEO_OK;
}

static geo_status resolve(geo_shape_kind kind, const geo_shape_options *o, shape_params *p)
{
    memset(p, 0, sizeof *p);
    if ((unsigned)kind >= GEO_SHAPE_KIND_COUNT)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "shape: unknown shape kind %d", (int)kind);
    const char *name = kind_names[kind];
    p->kind = kind;
    p->seams = o->seams;
    p->caps = !o->no_caps;
    p->max_vertices = o->max_vertices ? o->max_vertices : GEO_SHAPE_DEFAULT_MAX_VERTICES;
    geo_status s = GEO_OK;
    uint64_t nu, nv;

    switch (kind) {
    case GEO_SHAPE_SPHERE:
    case GEO_SHAPE_ELLIPSOID:
        s = check_count(name, "segments", o->segments, 32, 3, &p->nu);
        if (!s)
            s = check_count(name, "rings", o->rings, p->nu / 2 > 2 ? p->nu / 2 : 2, 2, &p->nv);
        if (!s && kind == GEO_SHAPE_SPHERE) {
            s = check_length(name, "radius", o->radius, 1.0, &p->radii[0]);
            p->radii[1] = p->radii[2] = p->radii[0];
        } else if (!s) {
            static const double fallback[3] = {1.0, 0.75, 0.5};
            static const char *const axis[3] = {"radii[0] (X)", "radii[1] (Y)", "radii[2] (Z)"};
            for (int k = 0; k < 3 && !s; k++)
                s = check_length(name, axis[k], o->radii[k], fallback[k], &p->radii[k]);
        }
        nu = p->nu, nv = p->nv;
        /* two pole rows of one vertex per slice, nv - 1 rows closed by a seam copy */
        p->vertices = 2 * nu + (nv - 1) * (nu + 1);
        p->faces = 2 * nu * (nv - 1);
        p->distinct = nu * (nv - 1) + 2;
        break;
    case GEO_SHAPE_ICOSPHERE:
        p->level = o->level == GEO_SHAPE_LEVEL_ZERO ? 0 : o->level ? o->level : 3;
        if (p->level > GEO_SHAPE_MAX_LEVEL)
            return geo_fail(GEO_ERR_LIMIT, "%s: level %u exceeds the limit of %u", name, p->level,
                            GEO_SHAPE_MAX_LEVEL);
        s = check_length(name, "radius", o->radius, 1.0, &p->radii[0]);
        p->radii[1] = p->radii[2] = p->radii[0];
        p->vertices = 10 * ((uint64_t)1 << (2 * p->level)) + 2;
        p->faces = 20 * ((uint64_t)1 << (2 * p->level));
        p->distinct = p->vertices;
        break;
    case GEO_SHAPE_TORUS:
        s = check_count(name, "segments", o->segments, 48, 3, &p->nu);
        if (!s)
            s = check_count(name, "rings", o->rings, p->nu / 2 > 3 ? p->nu / 2 : 3, 3, &p->nv);
        if (!s)
            s = check_length(name, "major radius", o->major_radius, 1.0, &p->major);
        if (!s)
            s = check_length(name, "minor radius", o->minor_radius, 0.25, &p->minor);
        if (!s && p->minor >= p->major)
            /* spindle and horn tori pass through the axis: not an embedded surface */
            s = geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: minor radius %g must be less than major radius %g",
                         name, p->minor, p->major);
        if (!s && p->major + p->minor > FLT_MAX)
            s = geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: major + minor radius overflows a float", name);
        nu = p->nu, nv = p->nv;
        p->vertices = (nu + 1) * (nv + 1);
        p->faces = 2 * nu * nv;
        p->distinct = nu * nv;
        break;
    case GEO_SHAPE_CONE:
    case GEO_SHAPE_CYLINDER:
        s = check_count(name, "segments", o->segments, 32, 3, &p->nu);
        if (!s)
            s = check_count(name, "rings", o->rings, 1, 1, &p->nv);
        if (!s)
            s = check_length(name, "radius", o->radius, 1.0, &p->radii[0]);
        if (!s)
            s = check_length(name, "height", o->height, 2.0, &p->height);
        nu = p->nu, nv = p->nv;
        if (kind == GEO_SHAPE_CYLINDER) {
            p->vertices = (nu + 1) * (nv + 1) + (p->caps ? 2 * (nu + 1) : 0);
            p->faces = 2 * nu * nv + (p->caps ? 2 * nu : 0);
            p->distinct = nu * (nv + 1) + (p->caps ? 2 : 0);
        } else {
            /* the apex row has one vertex per slice */
            p->vertices = (nu + 1) * nv + nu + (p->caps ? nu + 1 : 0);
            p->faces = 2 * nu * nv - nu + (p->caps ? nu : 0);
            p->distinct = nu * nv + 1 + (p->caps ? 1 : 0);
        }
        break;
    case GEO_SHAPE_BOX:
        s = check_count(name, "segments", o->segments, 1, 1, &p->nu);
        for (int k = 0; k < 3 && !s; k++)
            s = check_length(name, "size", o->size[k], 1.0, &p->size[k]);
        nu = p->nu;
        p->vertices = 6 * (nu + 1) * (nu + 1);
        p->faces = 12 * nu * nu;
        p->distinct = 6 * nu * nu + 2;
        break;
    case GEO_SHAPE_GRID:
        s = check_count(name, "segments", o->segments, 10, 1, &p->nu);
        if (!s)
            s = check_count(name, "rings", o->rings, p->nu, 1, &p->nv);
        for (int k = 0; k < 2 && !s; k++)
            s = check_length(name, "size", o->size[k], 1.0, &p->size[k]);
        nu = p->nu, nv = p->nv;
        p->vertices = (nu + 1) * (nv + 1);
        p->faces = 2 * nu * nv;
        p->distinct = p->vertices;
        break;
    }
    if (s)
        return s;
    if (p->vertices > p->max_vertices)
        return geo_fail(GEO_ERR_LIMIT, "%s: %llu vertices exceed the limit of %llu", name,
                        (unsigned long long)p->vertices, (unsigned long long)p->max_vertices);
    if (p->faces * 3 > UINT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "%s: %llu faces exceed the 32-bit index limit", name,
                        (unsigned long long)p->faces);
    return GEO_OK;
}

/* ---- mesh building ----------------------------------------------------- */

typedef struct builder {
    geo_mesh *mesh;
    geo_status status;
    uint32_t cursor; /* next vertex to fill; the counted vertices are added up front */
    uint32_t pending;
    uint32_t buffer[3 * 512]; /* triangles are handed to the mesh in batches */
} builder;

static uint32_t add_vertex(builder *b, const double pos[3], const double normal[3], double u, double v)
{
    geo_mesh *m = b->mesh;
    if (!b->status && b->cursor == m->vertex_count) /* icosphere seam copies */
        b->status = geo_mesh_add_vertices(m, 1, NULL);
    if (b->status)
        return 0;
    uint32_t i = b->cursor++;
    for (int k = 0; k < 3; k++) {
        m->positions[(size_t)i * 3 + k] = (float)pos[k];
        m->normals[(size_t)i * 3 + k] = (float)normal[k];
    }
    m->uvs[(size_t)i * 2 + 0] = (float)u;
    m->uvs[(size_t)i * 2 + 1] = (float)v;
    return i;
}

static void flush_faces(builder *b)
{
    if (!b->status && b->pending)
        b->status = geo_mesh_add_faces(b->mesh, b->buffer, b->pending, 3);
    b->pending = 0;
}

static void add_triangle(builder *b, uint32_t x, uint32_t y, uint32_t z)
{
    uint32_t *t = b->buffer + 3 * b->pending;
    t[0] = x, t[1] = y, t[2] = z;
    if (++b->pending == sizeof b->buffer / sizeof b->buffer[0] / 3)
        flush_faces(b);
}

static double angle_around(uint32_t i, uint32_t n)
{
    /* θ in [-π, π), from an index so that slice n and slice 0 coincide exactly */
    return -PI + 2.0 * PI * (double)(i % n) / (double)n;
}

/* ---- surfaces of revolution: the book's parametric forms ------------- */

/* A parametric surface sampled on an (iu, iv) grid: iu runs around the Z
 * axis (θ), iv along the profile. Row 0 and/or row nv may collapse to a pole
 * on the axis; the torus profile is periodic in iv. */
typedef struct surface {
    const shape_params *p;
    uint32_t nu, nv;
    bool pole_low, pole_high, periodic_v;
    /* Position and unit normal at grid point (iu, iv), iu < nu; poles give
     * their exact point on the axis whatever iu. */
    void (*eval)(const struct surface *s, uint32_t iu, uint32_t iv, double pos[3], double normal[3]);
    /* Normal given to the copy of a pole that serves slice iu. */
    void (*pole_normal)(const struct surface *s, uint32_t iu, bool high, double normal[3]);
} surface;

/* Ellipsoid (the sphere being the case rx = ry = rz), book §8.5:
 * x = rx cos φ cos θ, y = ry cos φ sin θ, z = rz sin φ. The normal is the
 * gradient of x²/rx² + y²/ry² + z²/rz². */
static void eval_ellipsoid(const surface *s, uint32_t iu, uint32_t iv, double pos[3], double normal[3])
{
    const double *r = s->p->radii;
    if (iv == 0 || iv == s->nv) {
        double sign = iv ? 1.0 : -1.0;
        pos[0] = pos[1] = 0.0;
        pos[2] = sign * r[2];
        normal[0] = normal[1] = 0.0;
        normal[2] = sign;
        return;
    }
    double phi = -0.5 * PI + PI * (double)iv / (double)s->nv;
    double theta = angle_around(iu, s->nu);
    double cp = cos(phi), sp = sin(phi), ct = cos(theta), st = sin(theta);
    pos[0] = r[0] * cp * ct;
    pos[1] = r[1] * cp * st;
    pos[2] = r[2] * sp;
    normal[0] = cp * ct / r[0];
    normal[1] = cp * st / r[1];
    normal[2] = sp / r[2];
    geo_d3_normalize(normal);
}

static void pole_normal_ellipsoid(const surface *s, uint32_t iu, bool high, double normal[3])
{
    (void)s, (void)iu;
    normal[0] = normal[1] = 0.0;
    normal[2] = high ? 1.0 : -1.0;
}

/* Torus, book §8.5 with rx = ry = rz = 1 and the tube radius made explicit:
 * x = (R + r cos φ) cos θ, y = (R + r cos φ) sin θ, z = r sin φ. */
static void eval_torus(const surface *s, uint32_t iu, uint32_t iv, double pos[3], double normal[3])
{
    double phi = angle_around(iv, s->nv);
    double theta = angle_around(iu, s->nu);
    double cp = cos(phi), sp = sin(phi), ct = cos(theta), st = sin(theta);
    double ring = s->p->major + s->p->minor * cp;
    pos[0] = ring * ct;
    pos[1] = ring * st;
    pos[2] = s->p->minor * sp;
    normal[0] = cp * ct;
    normal[1] = cp * st;
    normal[2] = sp;
}

static void eval_cylinder(const surface *s, uint32_t iu, uint32_t iv, double pos[3], double normal[3])
{
    double theta = angle_around(iu, s->nu);
    double h = s->p->height, r = s->p->radii[0];
    double ct = cos(theta), st = sin(theta);
    pos[0] = r * ct;
    pos[1] = r * st;
    pos[2] = -0.5 * h + h * (double)iv / (double)s->nv;
    normal[0] = ct;
    normal[1] = st;
    normal[2] = 0.0;
}

/* Cone side: the radius shrinks linearly from r at z = -h/2 to the apex at
 * z = h/2; the normal (h cos θ, h sin θ, r) / sqrt(h² + r²) is constant along
 * each generator line. */
static void cone_normal(const shape_params *p, double theta, double normal[3])
{
    double h = p->height, r = p->radii[0], len = sqrt(h * h + r * r);
    normal[0] = h * cos(theta) / len;
    normal[1] = h * sin(theta) / len;
    normal[2] = r / len;
}

static void eval_cone(const surface *s, uint32_t iu, uint32_t iv, double pos[3], double normal[3])
{
    double theta = angle_around(iu, s->nu);
    double h = s->p->height, r = s->p->radii[0];
    cone_normal(s->p, theta, normal);
    if (iv == s->nv) {
        pos[0] = pos[1] = 0.0;
        pos[2] = 0.5 * h;
        return;
    }
    double t = (double)iv / (double)s->nv;
    double rho = r * (1.0 - t);
    pos[0] = rho * cos(theta);
    pos[1] = rho * sin(theta);
    pos[2] = -0.5 * h + h * t;
}

static void pole_normal_cone(const surface *s, uint32_t iu, bool high, double normal[3])
{
    (void)high;
    /* the apex copy of slice iu faces the middle of that slice */
    cone_normal(s->p, -PI + 2.0 * PI * ((double)iu + 0.5) / (double)s->nu, normal);
}

/* Emits the grid of a surface: rows iv = 0..nv; a pole row has one vertex
 * per slice (each carrying that slice's normal and u), other rows nu + 1
 * vertices, the last repeating the first at u = 1. *rows receives the index
 * of each row's first vertex (nv + 1 entries). */
static void build_surface(builder *b, const surface *s, uint32_t *rows)
{
    uint32_t nu = s->nu, nv = s->nv;
    double pos[3], normal[3];
    for (uint32_t iv = 0; iv <= nv && !b->status; iv++) {
        bool pole = (iv == 0 && s->pole_low) || (iv == nv && s->pole_high);
        uint32_t row_iv = s->periodic_v && iv == nv ? 0 : iv;
        double v = (double)iv / (double)nv;
        rows[iv] = b->cursor;
        if (pole) {
            s->eval(s, 0, row_iv, pos, normal);
            for (uint32_t iu = 0; iu < nu; iu++) {
                s->pole_normal(s, iu, iv != 0, normal);
                add_vertex(b, pos, normal, ((double)iu + 0.5) / (double)nu, v);
            }
        } else {
            for (uint32_t iu = 0; iu <= nu; iu++) {
                s->eval(s, iu % nu, row_iv, pos, normal);
                add_vertex(b, pos, normal, (double)iu / (double)nu, v);
            }
        }
    }
    /* Quad (iu, iv) is a, b, c, d counter-clockwise from outside, since
     * dP/dθ x dP/dφ points outwards for every surface here. */
    for (uint32_t iv = 0; iv < nv && !b->status; iv++) {
        bool pole_below = iv == 0 && s->pole_low;
        bool pole_above = iv + 1 == nv && s->pole_high;
        for (uint32_t iu = 0; iu < nu; iu++) {
            uint32_t a = rows[iv] + iu, bb = a + 1;
            uint32_t d = rows[iv + 1] + iu, c = d + 1;
            if (pole_below)
                add_triangle(b, a, c, d);
            else if (pole_above)
                add_triangle(b, a, bb, d);
            else {
                add_triangle(b, a, bb, c);
                add_triangle(b, a, c, d);
            }
        }
    }
}

/* A flat disc closing a cone or cylinder at the grid row `iv` of the side,
 * as a fan around its centre. The rim repeats the side's positions (same
 * evaluation, same bits) so the welded layout joins them. */
static void build_cap(builder *b, const surface *side, uint32_t iv, bool top)
{
    uint32_t nu = side->nu;
    double pos[3], normal[3], up[3] = {0.0, 0.0, top ? 1.0 : -1.0};
    double centre[3] = {0.0, 0.0, (top ? 0.5 : -0.5) * side->p->height};
    uint32_t c = add_vertex(b, centre, up, 0.5, 0.5);
    uint32_t first = b->cursor;
    for (uint32_t iu = 0; iu < nu; iu++) {
        side->eval(side, iu, iv, pos, normal);
        double theta = angle_around(iu, nu);
        /* the bottom is seen from below: mirror u so the texture is not mirrored */
        double u = top ? 0.5 + 0.5 * cos(theta) : 0.5 - 0.5 * cos(theta);
        add_vertex(b, pos, up, u, 0.5 + 0.5 * sin(theta));
    }
    for (uint32_t iu = 0; iu < nu; iu++) {
        uint32_t r0 = first + iu, r1 = first + (iu + 1) % nu;
        if (top)
            add_triangle(b, c, r0, r1);
        else
            add_triangle(b, c, r1, r0);
    }
}

static void build_revolution(builder *b, const shape_params *p)
{
    surface s;
    memset(&s, 0, sizeof s);
    s.p = p;
    s.nu = p->nu;
    s.nv = p->nv;
    switch (p->kind) {
    case GEO_SHAPE_SPHERE:
    case GEO_SHAPE_ELLIPSOID:
        s.pole_low = s.pole_high = true;
        s.eval = eval_ellipsoid;
        s.pole_normal = pole_normal_ellipsoid;
        break;
    case GEO_SHAPE_TORUS:
        s.periodic_v = true;
        s.eval = eval_torus;
        break;
    case GEO_SHAPE_CYLINDER:
        s.eval = eval_cylinder;
        break;
    case GEO_SHAPE_CONE:
        s.pole_high = true;
        s.eval = eval_cone;
        s.pole_normal = pole_normal_cone;
        break;
    default:
        return;
    }
    uint32_t *rows = geo_alloc(b->mesh->allocator, ((size_t)s.nv + 1) * sizeof *rows);
    if (!rows) {
        b->status = geo_fail_oom();
        return;
    }
    build_surface(b, &s, rows);
    geo_free(b->mesh->allocator, rows, ((size_t)s.nv + 1) * sizeof *rows);
    if (p->caps && (p->kind == GEO_SHAPE_CYLINDER || p->kind == GEO_SHAPE_CONE)) {
        build_cap(b, &s, 0, false);
        if (p->kind == GEO_SHAPE_CYLINDER)
            build_cap(b, &s, s.nv, true);
    }
}

/* ---- box and grid ------------------------------------------------------ */

/* Coordinate of lattice plane i of n along an axis of length `size`; every
 * face evaluates shared edges through this one function. */
static double lattice(double size, uint32_t i, uint32_t n)
{
    return size * ((double)i / (double)n - 0.5);
}

static void build_box(builder *b, const shape_params *p)
{
    /* For each face: the axis of its normal and its sign, then the axes and
     * signs of u and v, chosen so that u x v is the outward normal. */
    static const int faces[6][6] = {
        {0, +1, 1, +1, 2, +1}, /* +X: u = +Y, v = +Z */
        {0, -1, 1, -1, 2, +1}, /* -X: u = -Y, v = +Z */
        {1, +1, 0, -1, 2, +1}, /* +Y: u = -X, v = +Z */
        {1, -1, 0, +1, 2, +1}, /* -Y: u = +X, v = +Z */
        {2, +1, 0, +1, 1, +1}, /* +Z: u = +X, v = +Y */
        {2, -1, 0, +1, 1, -1}, /* -Z: u = +X, v = -Y */
    };
    uint32_t n = p->nu;
    for (int f = 0; f < 6 && !b->status; f++) {
        const int *d = faces[f];
        double normal[3] = {0.0, 0.0, 0.0}, pos[3];
        normal[d[0]] = d[1];
        uint32_t first = b->cursor;
        for (uint32_t j = 0; j <= n; j++)
            for (uint32_t i = 0; i <= n; i++) {
                pos[d[0]] = lattice(p->size[d[0]], d[1] > 0 ? n : 0, n);
                pos[d[2]] = lattice(p->size[d[2]], d[3] > 0 ? i : n - i, n);
                pos[d[4]] = lattice(p->size[d[4]], d[5] > 0 ? j : n - j, n);
                add_vertex(b, pos, normal, (double)i / n, (double)j / n);
            }
        for (uint32_t j = 0; j < n; j++)
            for (uint32_t i = 0; i < n; i++) {
                uint32_t a = first + j * (n + 1) + i, c = a + n + 2;
                add_triangle(b, a, a + 1, c);
                add_triangle(b, a, c, c - 1);
            }
    }
}

static void build_grid(builder *b, const shape_params *p)
{
    uint32_t nx = p->nu, ny = p->nv;
    double normal[3] = {0.0, 0.0, 1.0}, pos[3] = {0.0, 0.0, 0.0};
    for (uint32_t j = 0; j <= ny; j++)
        for (uint32_t i = 0; i <= nx; i++) {
            pos[0] = lattice(p->size[0], i, nx);
            pos[1] = lattice(p->size[1], j, ny);
            add_vertex(b, pos, normal, (double)i / nx, (double)j / ny);
        }
    for (uint32_t j = 0; j < ny; j++)
        for (uint32_t i = 0; i < nx; i++) {
            uint32_t a = j * (nx + 1) + i, c = a + nx + 2;
            add_triangle(b, a, a + 1, c);
            add_triangle(b, a, c, c - 1);
        }
}

/* ---- icosphere --------------------------------------------------------- */

/* Midpoints are shared between the two faces of an edge, so the subdivided
 * mesh stays watertight. Edge (a, b) with a < b is recorded in one of a's
 * slots as (b, midpoint): no vertex of a subdivided icosahedron has more
 * than 6 neighbours, and a vertex's slots sit together in memory, which a
 * hash table's would not. */
#define ICOSPHERE_SLOTS 6

static uint32_t midpoint(uint32_t *slots, double *pos, uint32_t *count, uint32_t a, uint32_t b)
{
    if (a > b) {
        uint32_t t = a;
        a = b;
        b = t;
    }
    uint32_t *s = slots + (size_t)a * 2 * ICOSPHERE_SLOTS;
    int i = 0;
    while (i < ICOSPHERE_SLOTS - 1 && s[2 * i] != UINT32_MAX && s[2 * i] != b)
        i++;
    assert(s[2 * i] == UINT32_MAX || s[2 * i] == b);
    if (s[2 * i] == b)
        return s[2 * i + 1];
    uint32_t m = (*count)++;
    double *pm = pos + (size_t)m * 3;
    for (int k = 0; k < 3; k++)
        pm[k] = 0.5 * (pos[(size_t)a * 3 + k] + pos[(size_t)b * 3 + k]);
    geo_d3_normalize(pm); /* project the edge midpoint onto the sphere */
    s[2 * i] = b;
    s[2 * i + 1] = m;
    return m;
}

static double sphere_u(const double *q)
{
    return (atan2(q[1], q[0]) + PI) / (2.0 * PI);
}

static double sphere_v(const double *q)
{
    double z = q[2] < -1.0 ? -1.0 : q[2] > 1.0 ? 1.0 : q[2];
    return (asin(z) + 0.5 * PI) / PI;
}

static bool is_pole(const double *q)
{
    return q[0] == 0.0 && q[1] == 0.0;
}

static void build_icosphere(builder *b, const shape_params *p)
{
    const geo_allocator *al = b->mesh->allocator;
    size_t nvert = (size_t)p->vertices, nface = (size_t)p->faces;
    double *pos = geo_alloc(al, geo_array_bytes(nvert, 3 * sizeof(double)));
    uint32_t *tri = geo_alloc(al, geo_array_bytes(nface, 3 * sizeof(uint32_t)));
    uint32_t *next = geo_alloc(al, geo_array_bytes(nface, 3 * sizeof(uint32_t)));
    /* slots for the vertices of the last level subdivided */
    size_t slot_words = p->level > 0 ? (size_t)(10 * ((uint64_t)1 << (2 * (p->level - 1))) + 2) * 2 *
                                           ICOSPHERE_SLOTS
                                     : 0;
    uint32_t *slots = p->level > 0 ? geo_alloc(al, geo_array_bytes(slot_words, sizeof(uint32_t))) : NULL;
    uint32_t *plus_one = NULL; /* seam layout: index of each vertex's u + 1 copy */
    uint32_t count = 0, faces = 20;
    if (!pos || !tri || !next || (p->level > 0 && !slots)) {
        b->status = geo_fail_oom();
        goto done;
    }

    /* The icosahedron with a vertex at each pole: two rings of five at
     * z = ±1/sqrt(5), the lower ring turned by π/5. */
    double z = 1.0 / sqrt(5.0), rho = 2.0 / sqrt(5.0);
    pos[0] = 0.0, pos[1] = 0.0, pos[2] = 1.0;
    count = 1;
    for (uint32_t k = 0; k < 10; k++) {
        double theta = (k < 5 ? 2.0 * k : 2.0 * (k - 5) + 1.0) * PI / 5.0;
        double *q = pos + (size_t)count * 3;
        q[0] = rho * cos(theta), q[1] = rho * sin(theta), q[2] = k < 5 ? z : -z;
        count++;
    }
    pos[33] = 0.0, pos[34] = 0.0, pos[35] = -1.0;
    count = 12;
    for (uint32_t k = 0; k < 5; k++) {
        uint32_t u0 = 1 + k, u1 = 1 + (k + 1) % 5, l0 = 6 + k, l1 = 6 + (k + 1) % 5;
        uint32_t *f = tri + 12 * k;
        f[0] = 0, f[1] = u0, f[2] = u1;    /* around the north pole */
        f[3] = u0, f[4] = l0, f[5] = u1;   /* the band, pointing down */
        f[6] = u1, f[7] = l0, f[8] = l1;   /* the band, pointing up */
        f[9] = 11, f[10] = l1, f[11] = l0; /* around the south pole */
    }

    /* Loop subdivision's topology without its smoothing: each triangle
     * becomes four, the new vertices pushed out to the sphere. */
    for (uint32_t level = 0; level < p->level; level++) {
        memset(slots, 0xff, (size_t)count * 2 * ICOSPHERE_SLOTS * sizeof(uint32_t));
        for (uint32_t f = 0; f < faces; f++) {
            const uint32_t *v = tri + (size_t)f * 3;
            uint32_t ab = midpoint(slots, pos, &count, v[0], v[1]);
            uint32_t bc = midpoint(slots, pos, &count, v[1], v[2]);
            uint32_t ca = midpoint(slots, pos, &count, v[2], v[0]);
            uint32_t *o = next + (size_t)f * 12;
            o[0] = v[0], o[1] = ab, o[2] = ca;
            o[3] = ab, o[4] = v[1], o[5] = bc;
            o[6] = ca, o[7] = bc, o[8] = v[2];
            o[9] = ab, o[10] = bc, o[11] = ca;
        }
        faces *= 4;
        uint32_t *swap = tri;
        tri = next;
        next = swap;
    }

    double r = p->radii[0], q[3];
    for (uint32_t i = 0; i < count && !b->status; i++) {
        const double *n = pos + (size_t)i * 3;
        for (int k = 0; k < 3; k++)
            q[k] = r * n[k];
        add_vertex(b, q, n, sphere_u(n), sphere_v(n));
    }
    if (!p->seams) {
        for (uint32_t f = 0; f < faces; f++)
            add_triangle(b, tri[f * 3], tri[f * 3 + 1], tri[f * 3 + 2]);
        goto done;
    }

    /* Seam layout: count the copies first, so the limit holds before growing. */
    plus_one = geo_alloc(al, geo_array_bytes(count, sizeof(uint32_t)));
    if (!plus_one) {
        b->status = geo_fail_oom();
        goto done;
    }
    memset(plus_one, 0xff, (size_t)count * sizeof(uint32_t));
    uint64_t extra = 0;
    uint32_t pole_taken[2] = {0, 0}; /* north (vertex 0), south (vertex 11) */
    for (uint32_t f = 0; f < faces; f++) {
        const uint32_t *v = tri + (size_t)f * 3;
        double lo = 2.0, hi = -1.0;
        for (int k = 0; k < 3; k++) {
            const double *c = pos + (size_t)v[k] * 3;
            if (is_pole(c)) {
                extra++; /* one copy per face, less the originals below */
                continue;
            }
            double u = b->mesh->uvs[(size_t)v[k] * 2];
            lo = u < lo ? u : lo;
            hi = u > hi ? u : hi;
        }
        if (hi - lo > 0.5)
            for (int k = 0; k < 3; k++) {
                const double *c = pos + (size_t)v[k] * 3;
                if (!is_pole(c) && b->mesh->uvs[(size_t)v[k] * 2] < 0.5 && plus_one[v[k]] == UINT32_MAX) {
                    plus_one[v[k]] = 0; /* marked; assigned below */
                    extra++;
                }
            }
    }
    extra -= 2;
    if (count + extra > p->max_vertices) {
        b->status = geo_fail(GEO_ERR_LIMIT, "icosphere: %llu vertices exceed the limit of %llu",
                             (unsigned long long)(count + extra), (unsigned long long)p->max_vertices);
        goto done;
    }
    b->status = geo_mesh_reserve(b->mesh, (uint32_t)(count + extra), faces, faces * 3);
    for (uint32_t i = 0; i < count && !b->status; i++)
        if (plus_one[i] == 0) {
            const double *n = pos + (size_t)i * 3;
            for (int k = 0; k < 3; k++)
                q[k] = r * n[k];
            plus_one[i] = add_vertex(b, q, n, sphere_u(n) + 1.0, sphere_v(n));
        }
    for (uint32_t f = 0; f < faces && !b->status; f++) {
        uint32_t v[3];
        memcpy(v, tri + (size_t)f * 3, sizeof v);
        double lo = 2.0, hi = -1.0;
        int pole = -1;
        for (int k = 0; k < 3; k++) {
            const double *c = pos + (size_t)v[k] * 3;
            if (is_pole(c)) {
                pole = k;
                continue;
            }
            double u = b->mesh->uvs[(size_t)v[k] * 2];
            lo = u < lo ? u : lo;
            hi = u > hi ? u : hi;
        }
        double usum = 0.0;
        for (int k = 0; k < 3; k++) {
            if (k == pole)
                continue;
            if (hi - lo > 0.5 && b->mesh->uvs[(size_t)v[k] * 2] < 0.5)
                v[k] = plus_one[v[k]];
            usum += b->mesh->uvs[(size_t)v[k] * 2];
        }
        if (pole >= 0) {
            /* the first face at a pole takes the original vertex, the others copies */
            uint32_t *first_use = &pole_taken[v[pole] == 0 ? 0 : 1];
            const double *n = pos + (size_t)v[pole] * 3;
            if (!*first_use) {
                *first_use = 1;
                b->mesh->uvs[(size_t)v[pole] * 2] = (float)(0.5 * usum);
            } else {
                for (int k = 0; k < 3; k++)
                    q[k] = r * n[k];
                v[pole] = add_vertex(b, q, n, 0.5 * usum, sphere_v(n));
            }
        }
        add_triangle(b, v[0], v[1], v[2]);
    }

done:
    geo_free(al, plus_one, (size_t)count * sizeof(uint32_t));
    geo_free(al, slots, slot_words * sizeof(uint32_t));
    geo_free(al, pos, nvert * 3 * sizeof(double));
    geo_free(al, tri, nface * 3 * sizeof(uint32_t));
    geo_free(al, next, nface * 3 * sizeof(uint32_t));
}

/* ---- welding the seam layout into the watertight one -------------------- */

/* Equality by value: -0 and +0 are one position (hash_position folds them
 * too) and a NaN is never equal to anything. */
static inline bool same_position(const void *context, uint32_t v, const void *key)
{
    const float *q = (const float *)context + (size_t)v * 3, *p = key;
    return q[0] == p[0] && q[1] == p[1] && q[2] == p[2];
}

static uint64_t position_rehash(const void *context, uint32_t v)
{
    return hash_position((const float *)context + (size_t)v * 3);
}

/* A copy's (new index, normal bits), for the set of normals already met per vertex. */
typedef struct normal_key {
    const geo_mesh *mesh;
    const uint32_t *remap;
} normal_key;

static inline uint64_t normal_hash(const normal_key *k, uint32_t v)
{
    uint32_t w[4] = {k->remap[v]};
    memcpy(w + 1, k->mesh->normals + (size_t)v * 3, 12);
    return hash_words(w, 4);
}

static uint64_t normal_rehash(const void *context, uint32_t v) { return normal_hash(context, v); }

/* Same vertex and the same normal, bit for bit. */
static inline bool same_normal(const void *context, uint32_t e, const void *key)
{
    const normal_key *k = context;
    uint32_t v = *(const uint32_t *)key;
    return k->remap[e] == k->remap[v] &&
           memcmp(k->mesh->normals + (size_t)e * 3, k->mesh->normals + (size_t)v * 3, 12) == 0;
}

/* Merges vertices with equal positions, keeping the first copy's UV and the
 * normalised sum of the copies' distinct normals: a crease gets the mean of
 * its sides' analytic normals, however many seam copies each side has. New
 * indices keep the order of first copies. Copies are few (seams and
 * creases), so only they go through the normal bookkeeping. */
static geo_status weld_positions(geo_mesh *m)
{
    const geo_allocator *al = m->allocator;
    uint32_t n = m->vertex_count;
    size_t copy_capacity = 0, copy_count = 0;
    id_table table = {NULL, 0, 0, al, NULL, NULL}, seen = {NULL, 0, 0, al, NULL, NULL};
    uint32_t *remap = geo_alloc(al, (size_t)n * sizeof(uint32_t));
    uint32_t *copies = NULL; /* pairs: copy, its first copy (old indices) */
    geo_status status = remap ? geo_id_table_init(&table, al, n, position_rehash, m->positions) : geo_fail_oom();
    if (status)
        goto done;
    uint32_t kept = 0;
    for (uint32_t v = 0; v < n; v++) {
        const float *p = m->positions + (size_t)v * 3;
        uint64_t h = hash_position(p);
        size_t slot;
        uint32_t first = id_table_find(&table, h, same_position, m->positions, p, &slot);
        if (first == UINT32_MAX) {
            id_table_put_at(&table, slot, h, v); /* sized for all n: never grows */
            remap[v] = kept++;
            continue;
        }
        remap[v] = remap[first];
        if (!geo_grow(al, (void **)&copies, &copy_capacity, copy_count + 1, 2 * sizeof(uint32_t), 256)) {
            status = geo_fail_oom();
            goto done;
        }
        copies[copy_count * 2] = v;
        copies[copy_count * 2 + 1] = first;
        copy_count++;
    }

    /* A copy adds its normal to its first copy's unless a copy of the same
     * vertex (the first included) already has that normal, bit for bit: a
     * seam copy repeats its side's normal, a crease brings a new one. The
     * decisions read the original normals, so they are all made before any
     * sum is written; a copy's slot in `copies` is cleared when it repeats. */
    normal_key nk = {m, remap};
    if ((status = geo_id_table_init(&seen, al, copy_count * 2, normal_rehash, &nk)))
        goto done;
    for (size_t i = 0; i < copy_count * 2; i++) {
        /* visit every first copy before the copies, so theirs is never dropped */
        size_t c = i < copy_count ? i * 2 + 1 : (i - copy_count) * 2;
        uint32_t v = copies[c];
        uint64_t h = normal_hash(&nk, v);
        size_t slot;
        bool repeated = id_table_find(&seen, h, same_normal, &nk, &v, &slot) != UINT32_MAX;
        if (!repeated)
            id_table_put_at(&seen, slot, h, v); /* at most copy_count * 2: never grows */
        else if (i >= copy_count)
            copies[c] = UINT32_MAX;
    }
    for (size_t i = 0; i < copy_count; i++)
        if (copies[i * 2] != UINT32_MAX)
            for (int k = 0; k < 3; k++)
                m->normals[(size_t)copies[i * 2 + 1] * 3 + k] += m->normals[(size_t)copies[i * 2] * 3 + k];
    for (size_t i = 0; i < copy_count; i++) {
        float *nf = m->normals + (size_t)copies[i * 2 + 1] * 3;
        double d[3] = {nf[0], nf[1], nf[2]};
        geo_d3_normalize(d); /* idempotent for first copies met twice, up to rounding */
        for (int k = 0; k < 3; k++)
            nf[k] = (float)d[k];
    }

    /* Compact in increasing order: each first copy moves down to its new
     * index, never over one not yet moved. */
    uint32_t next_new = 0;
    for (uint32_t v = 0; v < n; v++) {
        if (remap[v] != next_new)
            continue; /* a later copy */
        memmove(m->positions + (size_t)next_new * 3, m->positions + (size_t)v * 3, 3 * sizeof(float));
        memmove(m->normals + (size_t)next_new * 3, m->normals + (size_t)v * 3, 3 * sizeof(float));
        memmove(m->uvs + (size_t)next_new * 2, m->uvs + (size_t)v * 2, 2 * sizeof(float));
        next_new++;
    }
    uint32_t corners = m->face_offsets[m->face_count];
    for (uint32_t i = 0; i < corners; i++)
        m->indices[i] = remap[m->indices[i]];
    m->vertex_count = kept; /* only shrinks: capacities stay valid */
done:
    if (table.slots)
        geo_id_table_free(&table);
    if (seen.slots)
        geo_id_table_free(&seen);
    geo_free(al, remap, (size_t)n * sizeof(uint32_t));
    geo_free(al, copies, copy_capacity * 2 * sizeof(uint32_t));
    return status;
}

/* ---- entry point ------------------------------------------------------- */

geo_status geo_shape_create(geo_shape_kind kind, const geo_shape_options *options, geo_mesh **out)
{
    *out = NULL;
    geo_shape_options defaults = geo_shape_options_default();
    if (!options)
        options = &defaults;
    shape_params p;
    geo_status s = resolve(kind, options, &p);
    if (s)
        return s;

    builder b;
    b.status = geo_mesh_create(options->allocator, &b.mesh);
    b.pending = 0;
    b.cursor = 0;
    if (b.status)
        return b.status;
    b.status = geo_mesh_enable_attributes(b.mesh, GEO_ATTR_NORMAL | GEO_ATTR_UV);
    if (!b.status)
        b.status = geo_mesh_reserve(b.mesh, (uint32_t)p.vertices, (uint32_t)p.faces, (uint32_t)(p.faces * 3));
    if (!b.status)
        b.status = geo_mesh_add_vertices(b.mesh, (uint32_t)p.vertices, NULL);
    if (!b.status) {
        switch (kind) {
        case GEO_SHAPE_ICOSPHERE: build_icosphere(&b, &p); break;
        case GEO_SHAPE_BOX: build_box(&b, &p); break;
        case GEO_SHAPE_GRID: build_grid(&b, &p); break;
        default: build_revolution(&b, &p); break;
        }
        flush_faces(&b);
        assert(b.status || b.cursor == b.mesh->vertex_count); /* resolve() counted every vertex */
    }
    /* The icosphere is generated welded; the grid has nothing to weld. */
    if (!b.status && !p.seams && kind != GEO_SHAPE_ICOSPHERE && kind != GEO_SHAPE_GRID) {
        b.status = weld_positions(b.mesh);
        /* Points closer than float spacing collapse into one: the surface
         * would no longer be the watertight one promised, so refuse. */
        if (!b.status && b.mesh->vertex_count != p.distinct)
            b.status = geo_fail(GEO_ERR_INVALID_ARGUMENT,
                                "%s: the tessellation is finer than float precision resolves "
                                "(%u distinct positions, %llu expected); use fewer segments or rings",
                                geo_shape_kind_name(kind), b.mesh->vertex_count,
                                (unsigned long long)p.distinct);
    }
    if (b.status) {
        geo_mesh_destroy(b.mesh);
        return b.status;
    }
    *out = b.mesh;
    return GEO_OK;
}
