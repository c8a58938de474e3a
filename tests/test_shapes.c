/* Shapes: counts, topology, areas and volumes against closed forms derived
 * from the parametric definitions, analytic normals, UV layout, limits. */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/shapes.h"

#define PI 3.14159265358979323846

static geo_mesh *make(geo_shape_kind kind, const geo_shape_options *o)
{
    geo_mesh *m = NULL;
    assert_geo_ok(geo_shape_create(kind, o, &m));
    assert_non_null(m);
    assert_non_null(m->normals);
    assert_non_null(m->uvs);
    assert_true(geo_mesh_is_triangles(m));
    assert_geo_ok(geo_mesh_check(m));
    return m;
}

static double rel_err(double got, double want)
{
    return fabs(got - want) / fabs(want);
}

/* ---- topology, computed here from directed edges ---------------------- */

typedef struct topo {
    uint64_t directed, boundary, duplicated; /* duplicated: a directed edge used twice */
    uint32_t vertices, components;
    int64_t euler;
} topo;

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static const float *sort_positions;
static int cmp_by_position(const void *a, const void *b)
{
    const float *p = sort_positions + (size_t)*(const uint32_t *)a * 3;
    const float *q = sort_positions + (size_t)*(const uint32_t *)b * 3;
    for (int k = 0; k < 3; k++)
        if (p[k] != q[k])
            return p[k] < q[k] ? -1 : 1;
    return 0;
}

static uint32_t find_root(uint32_t *parent, uint32_t x)
{
    while (parent[x] != x)
        x = parent[x] = parent[parent[x]];
    return x;
}

/* Edges by vertex index, or by position when `by_position` (vertices with
 * equal coordinates taken as one), counted independently of the library. */
static topo topology(const geo_mesh *m, bool by_position)
{
    uint32_t n = m->vertex_count;
    uint32_t *id = malloc(sizeof(uint32_t) * (n ? n : 1));
    for (uint32_t i = 0; i < n; i++)
        id[i] = i;
    if (by_position) {
        uint32_t *order = malloc(sizeof(uint32_t) * (n ? n : 1));
        for (uint32_t i = 0; i < n; i++)
            order[i] = i;
        sort_positions = m->positions;
        qsort(order, n, sizeof *order, cmp_by_position);
        for (uint32_t i = 1; i < n; i++)
            if (cmp_by_position(&order[i - 1], &order[i]) == 0)
                id[order[i]] = id[order[i - 1]];
        free(order);
    }
    uint64_t corners = m->face_offsets[m->face_count];
    uint64_t *edges = malloc(sizeof(uint64_t) * (corners ? corners : 1));
    uint32_t *parent = malloc(sizeof(uint32_t) * (n ? n : 1));
    bool *used = calloc(n ? n : 1, 1);
    for (uint32_t i = 0; i < n; i++)
        parent[i] = i;
    uint64_t e = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t k = geo_mesh_face_size(m, f);
        for (uint32_t i = 0; i < k; i++) {
            uint32_t a = id[c[i]], b = id[c[(i + 1) % k]];
            edges[e++] = ((uint64_t)a << 32) | b;
            used[a] = true;
            uint32_t ra = find_root(parent, a), rb = find_root(parent, b);
            if (ra != rb)
                parent[ra] = rb;
        }
    }
    qsort(edges, e, sizeof *edges, cmp_u64);
    topo t;
    memset(&t, 0, sizeof t);
    t.directed = e;
    uint64_t undirected = 0;
    for (uint64_t i = 0; i < e; i++) {
        if (i > 0 && edges[i] == edges[i - 1]) {
            t.duplicated++;
            continue;
        }
        uint64_t reverse = (edges[i] << 32) | (edges[i] >> 32);
        if (!bsearch(&reverse, edges, e, sizeof *edges, cmp_u64)) {
            t.boundary++;
            undirected += 2; /* counted once below */
        } else {
            undirected += 1;
        }
    }
    for (uint32_t i = 0; i < n; i++)
        if (used[i]) {
            t.vertices++;
            if (find_root(parent, i) == i)
                t.components++;
        }
    t.euler = (int64_t)t.vertices - (int64_t)(undirected / 2) + (int64_t)m->face_count;
    free(id);
    free(edges);
    free(parent);
    free(used);
    return t;
}

/* geo_mesh_validate's report, when this build has it (the mesh module may
 * still be a stub); returns false when it is unsupported. */
static bool validated(const geo_mesh *m, geo_mesh_report *r)
{
    geo_status s = geo_mesh_validate(m, r);
    if (s == GEO_ERR_UNSUPPORTED)
        return false;
    assert_geo_ok(s);
    return true;
}

typedef struct shape_case {
    geo_shape_kind kind;
    geo_shape_options options;
    bool closed;
    int euler;
    uint64_t vertices, faces; /* in the default (welded) layout */
} shape_case;

static shape_case make_case(geo_shape_kind kind, uint32_t segments, uint32_t rings)
{
    shape_case c;
    memset(&c, 0, sizeof c);
    c.kind = kind;
    c.options.segments = segments;
    c.options.rings = rings;
    c.closed = true;
    c.euler = 2;
    uint64_t n = segments, r = rings;
    switch (kind) {
    case GEO_SHAPE_SPHERE:
    case GEO_SHAPE_ELLIPSOID: c.vertices = n * (r - 1) + 2, c.faces = 2 * n * (r - 1); break;
    case GEO_SHAPE_TORUS: c.vertices = n * r, c.faces = 2 * n * r, c.euler = 0; break;
    case GEO_SHAPE_CYLINDER: c.vertices = n * (r + 1) + 2, c.faces = 2 * n * r + 2 * n; break;
    case GEO_SHAPE_CONE: c.vertices = n * r + 2, c.faces = 2 * n * r; break;
    case GEO_SHAPE_BOX: c.vertices = 6 * n * n + 2, c.faces = 12 * n * n; break;
    case GEO_SHAPE_GRID:
        c.vertices = (n + 1) * (r + 1), c.faces = 2 * n * r, c.closed = false, c.euler = 1;
        break;
    case GEO_SHAPE_ICOSPHERE: /* segments = level here */
        c.options.segments = 0;
        c.options.level = segments ? segments : GEO_SHAPE_LEVEL_ZERO;
        c.vertices = 10 * ((uint64_t)1 << (2 * segments)) + 2;
        c.faces = 20 * ((uint64_t)1 << (2 * segments));
        break;
    }
    return c;
}

static void check_case_topology(const shape_case *c)
{
    geo_shape_options o = c->options;
    geo_mesh *m = make(c->kind, &o);
    assert_int_equal(m->vertex_count, c->vertices);
    assert_int_equal(m->face_count, c->faces);
    topo t = topology(m, false);
    assert_int_equal(t.duplicated, 0); /* consistent orientation, no edge in > 2 faces */
    assert_int_equal(t.vertices, m->vertex_count); /* nothing unreferenced */
    assert_int_equal(t.components, 1);
    assert_int_equal(t.euler, c->euler);
    if (c->closed)
        assert_int_equal(t.boundary, 0);
    assert_int_equal(geo_shape_is_closed(c->kind, &o), c->closed);
    geo_mesh_report r;
    if (validated(m, &r)) {
        if (c->closed) {
            assert_int_equal(r.boundary_edges, 0);
            assert_true(r.closed);
        }
        assert_int_equal(r.nonmanifold_edges, 0);
        assert_int_equal(r.nonmanifold_vertices, 0);
        assert_int_equal(r.inconsistent_edges, 0);
        assert_int_equal(r.degenerate_faces, 0);
        assert_int_equal(r.duplicate_faces, 0);
        assert_int_equal(r.unreferenced_vertices, 0);
        assert_int_equal(r.components, 1);
        assert_int_equal(r.euler, c->euler);
        assert_true(r.manifold);
        assert_true(r.oriented);
    }
    if (c->closed)
        assert_true(geo_mesh_volume(m) > 0);
    geo_mesh_destroy(m);

    /* The seam layout is the same surface, closed once equal positions are one vertex. */
    o.seams = true;
    m = make(c->kind, &o);
    assert_true(m->vertex_count >= c->vertices);
    assert_int_equal(m->face_count, c->faces);
    t = topology(m, true);
    assert_int_equal(t.duplicated, 0);
    assert_int_equal(t.vertices, c->vertices);
    assert_int_equal(t.components, 1);
    assert_int_equal(t.euler, c->euler);
    if (c->closed)
        assert_int_equal(t.boundary, 0);
    t = topology(m, false);
    assert_int_equal(t.vertices, m->vertex_count);
    /* as the header promises: geo_mesh_weld by position restores the watertight mesh */
    geo_weld_options w = geo_weld_options_default();
    w.positions_only = true;
    geo_weld_stats ws;
    geo_status s = geo_mesh_weld(m, &w, NULL, &ws);
    if (s != GEO_ERR_UNSUPPORTED) {
        assert_geo_ok(s);
        assert_int_equal(m->vertex_count, c->vertices);
        assert_int_equal(ws.faces_dropped, 0);
        geo_mesh_report r;
        if (validated(m, &r)) {
            assert_int_equal(r.boundary_edges, c->closed ? 0 : r.boundary_edges);
            assert_int_equal(r.nonmanifold_edges, 0);
            assert_int_equal(r.euler, c->euler);
            assert_true(r.oriented);
        }
    }
    geo_mesh_destroy(m);
}

static void test_topology(void **state)
{
    (void)state;
    static const struct {
        geo_shape_kind kind;
        uint32_t segments, rings;
    } cases[] = {
        {GEO_SHAPE_SPHERE, 3, 2},    {GEO_SHAPE_SPHERE, 32, 16},   {GEO_SHAPE_SPHERE, 7, 5},
        {GEO_SHAPE_ELLIPSOID, 24, 9}, {GEO_SHAPE_TORUS, 3, 3},      {GEO_SHAPE_TORUS, 40, 13},
        {GEO_SHAPE_CYLINDER, 3, 1},  {GEO_SHAPE_CYLINDER, 17, 4},  {GEO_SHAPE_CONE, 3, 1},
        {GEO_SHAPE_CONE, 20, 3},     {GEO_SHAPE_BOX, 1, 0},        {GEO_SHAPE_BOX, 5, 0},
        {GEO_SHAPE_GRID, 1, 1},      {GEO_SHAPE_GRID, 6, 3},       {GEO_SHAPE_ICOSPHERE, 0, 0},
        {GEO_SHAPE_ICOSPHERE, 1, 0}, {GEO_SHAPE_ICOSPHERE, 4, 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        shape_case c = make_case(cases[i].kind, cases[i].segments, cases[i].rings);
        check_case_topology(&c);
    }
}

/* Every small combination: valid ones give the right topology in both
 * layouts, invalid ones are refused. */
static void test_parameter_sweep(void **state)
{
    (void)state;
    static const uint32_t counts[] = {1, 2, 3, 4, 5, 8};
    for (unsigned k = 0; k < GEO_SHAPE_KIND_COUNT; k++) {
        geo_shape_kind kind = (geo_shape_kind)k;
        if (kind == GEO_SHAPE_ICOSPHERE)
            continue; /* its levels are covered above */
        for (size_t i = 0; i < 6; i++)
            for (size_t j = 0; j < 6; j++)
                for (int variant = 0; variant < 4; variant++) {
                    geo_shape_options o = geo_shape_options_default();
                    o.segments = counts[i];
                    o.rings = counts[j];
                    o.seams = variant & 1;
                    o.no_caps = variant & 2;
                    uint32_t min_segments = kind == GEO_SHAPE_BOX || kind == GEO_SHAPE_GRID ? 1 : 3;
                    uint32_t min_rings = kind == GEO_SHAPE_SPHERE || kind == GEO_SHAPE_ELLIPSOID ? 2
                                         : kind == GEO_SHAPE_TORUS                              ? 3
                                                                                                : 1;
                    if (kind == GEO_SHAPE_BOX)
                        min_rings = 0; /* unused */
                    geo_mesh *m = NULL;
                    geo_status st = geo_shape_create(kind, &o, &m);
                    if (o.segments < min_segments || o.rings < min_rings) {
                        assert_int_equal(st, GEO_ERR_INVALID_ARGUMENT);
                        assert_null(m);
                        continue;
                    }
                    assert_geo_ok(st);
                    bool closed = geo_shape_is_closed(kind, &o);
                    int euler = kind == GEO_SHAPE_TORUS ? 0 : closed ? 2 : kind == GEO_SHAPE_CYLINDER ? 0 : 1;
                    topo t = topology(m, o.seams);
                    if (t.duplicated || t.components != 1 || t.euler != euler || (closed && t.boundary))
                        fail_msg("%s %ux%u seams=%d no_caps=%d: duplicated %llu, components %u, euler %lld, "
                                 "boundary %llu",
                                 geo_shape_kind_name(kind), o.segments, o.rings, o.seams, o.no_caps,
                                 (unsigned long long)t.duplicated, t.components, (long long)t.euler,
                                 (unsigned long long)t.boundary);
                    geo_mesh_report r;
                    if (!o.seams && validated(m, &r)) {
                        assert_int_equal(r.degenerate_faces, 0);
                        assert_int_equal(r.duplicate_faces, 0);
                        assert_int_equal(r.nonmanifold_vertices, 0);
                        assert_int_equal(r.closed, closed);
                    }
                    if (closed)
                        assert_true(geo_mesh_volume(m) > 0);
                    geo_mesh_destroy(m);
                }
    }
}

static void test_open_ends(void **state)
{
    (void)state;
    geo_shape_options o = geo_shape_options_default();
    o.segments = 12;
    o.rings = 3;
    o.no_caps = true;
    /* an open cylinder is an annulus (χ = 0, two boundary loops), an open cone a disc (χ = 1) */
    geo_mesh *m = make(GEO_SHAPE_CYLINDER, &o);
    assert_false(geo_shape_is_closed(GEO_SHAPE_CYLINDER, &o));
    topo t = topology(m, false);
    assert_int_equal(t.boundary, 2 * 12);
    assert_int_equal(t.euler, 0);
    assert_int_equal(t.duplicated, 0);
    geo_mesh_destroy(m);
    m = make(GEO_SHAPE_CONE, &o);
    t = topology(m, false);
    assert_int_equal(t.boundary, 12);
    assert_int_equal(t.euler, 1);
    geo_mesh_destroy(m);
    m = make(GEO_SHAPE_GRID, &o);
    t = topology(m, false);
    assert_int_equal(t.boundary, 2 * (12 + 3));
    geo_mesh_destroy(m);
}

/* ---- areas and volumes ------------------------------------------------- */

/* The tessellated surfaces of revolution have a closed-form area and volume,
 * derived from the profile polygon (ρ_i, z_i) swept through n slices. Each
 * band between two profile points is n planar isosceles trapezoids with
 * parallel sides 2ρ sin(π/n); the horizontal section of one slice wedge
 * between radii ρ1 < ρ2 has area (ρ2² - ρ1²) sin(2π/n) / 2, so the volume is
 * n sin(2π/n) times the profile's first moment ∫∫ ρ dA (the discrete Pappus
 * theorem). */
typedef struct profile {
    double rho[4200], z[4200];
    int count;
    bool closed; /* the torus: last point joins the first */
} profile;

static void revolution_area_volume(const profile *p, uint32_t n, double *area, double *volume)
{
    double s = sin(PI / n), a = 0, moment = 0;
    int segments = p->closed ? p->count : p->count - 1;
    for (int i = 0; i < segments; i++) {
        int j = (i + 1) % p->count;
        double top = 2 * p->rho[i] * s, bottom = 2 * p->rho[j] * s;
        double dr = p->rho[i] - p->rho[j], dz = p->z[i] - p->z[j];
        double half = 0.5 * (top - bottom);
        a += 0.5 * (top + bottom) * sqrt(dr * dr + dz * dz - half * half);
    }
    /* first moment of the polygon closed along the axis (shoelace form) */
    for (int i = 0; i < p->count; i++) {
        int j = (i + 1) % p->count;
        moment += (p->rho[i] + p->rho[j]) * (p->rho[i] * p->z[j] - p->rho[j] * p->z[i]);
    }
    *area = n * a;
    *volume = n * sin(2 * PI / n) * fabs(moment) / 6;
}

static void ellipse_profile(profile *p, double a, double c, uint32_t rings)
{
    p->count = 0;
    p->closed = false;
    for (uint32_t i = 0; i <= rings; i++) {
        double phi = -PI / 2 + PI * i / rings;
        p->rho[p->count] = i == 0 || i == rings ? 0 : a * cos(phi);
        p->z[p->count++] = c * sin(phi);
    }
}

static void check_area_volume(const geo_mesh *m, double area, double volume)
{
    double got_a = geo_mesh_area(m), got_v = geo_mesh_volume(m);
    if (rel_err(got_a, area) > 2e-6 || rel_err(got_v, volume) > 2e-6)
        fail_msg("area %.9g (want %.9g), volume %.9g (want %.9g)", got_a, area, got_v, volume);
}

static void test_revolution_exact(void **state)
{
    (void)state;
    static profile p;
    double area, volume;
    for (int seams = 0; seams < 2; seams++) {
        geo_shape_options o = geo_shape_options_default();
        o.seams = seams;

        o.segments = 40, o.rings = 17, o.radius = 1.7f;
        geo_mesh *m = make(GEO_SHAPE_SPHERE, &o);
        ellipse_profile(&p, 1.7f, 1.7f, 17);
        revolution_area_volume(&p, 40, &area, &volume);
        check_area_volume(m, area, volume);
        geo_mesh_destroy(m);

        /* a spheroid is a surface of revolution too */
        o.radii[0] = o.radii[1] = 1.25f, o.radii[2] = 0.5f;
        m = make(GEO_SHAPE_ELLIPSOID, &o);
        ellipse_profile(&p, 1.25f, 0.5f, 17);
        revolution_area_volume(&p, 40, &area, &volume);
        check_area_volume(m, area, volume);
        geo_mesh_destroy(m);

        /* a triaxial ellipsoid is the unit sphere's mesh under diag(a, b, c): volume scales by abc */
        o.radii[0] = 2.0f, o.radii[1] = 0.75f, o.radii[2] = 0.5f;
        m = make(GEO_SHAPE_ELLIPSOID, &o);
        ellipse_profile(&p, 1, 1, 17);
        revolution_area_volume(&p, 40, &area, &volume);
        assert_true(rel_err(geo_mesh_volume(m), volume * 2.0 * 0.75 * 0.5) < 2e-6);
        geo_mesh_destroy(m);

        o.segments = 36, o.rings = 5, o.radius = 0.8f, o.height = 3.0f;
        m = make(GEO_SHAPE_CYLINDER, &o);
        p.count = 0, p.closed = false;
        p.rho[p.count] = 0, p.z[p.count++] = -1.5;
        for (int i = 0; i <= 5; i++)
            p.rho[p.count] = 0.8f, p.z[p.count++] = -1.5 + 3.0 * i / 5;
        p.rho[p.count] = 0, p.z[p.count++] = 1.5;
        revolution_area_volume(&p, 36, &area, &volume);
        check_area_volume(m, area, volume);
        /* and the prism's elementary closed form */
        double base = 0.5 * 36 * 0.8f * 0.8f * sin(2 * PI / 36);
        assert_true(rel_err(volume, base * 3.0) < 1e-12);
        geo_mesh_destroy(m);

        m = make(GEO_SHAPE_CONE, &o);
        p.count = 0;
        p.rho[p.count] = 0, p.z[p.count++] = -1.5;
        for (int i = 0; i <= 5; i++)
            p.rho[p.count] = 0.8f * (1.0 - i / 5.0), p.z[p.count++] = -1.5 + 3.0 * i / 5;
        revolution_area_volume(&p, 36, &area, &volume);
        check_area_volume(m, area, volume);
        /* pyramid: base area times height / 3; slant faces of height sqrt(h² + (r cos(π/n))²) */
        assert_true(rel_err(volume, base * 3.0 / 3.0) < 1e-12);
        double r = 0.8f, slant = 36 * r * sin(PI / 36) * sqrt(9.0 + r * r * cos(PI / 36) * cos(PI / 36));
        assert_true(rel_err(area, base + slant) < 1e-12);
        geo_mesh_destroy(m);

        o.segments = 30, o.rings = 11, o.major_radius = 2.0f, o.minor_radius = 0.6f;
        m = make(GEO_SHAPE_TORUS, &o);
        p.count = 0, p.closed = true;
        for (int i = 0; i < 11; i++) {
            double phi = -PI + 2 * PI * i / 11;
            p.rho[p.count] = 2.0 + 0.6f * cos(phi), p.z[p.count++] = 0.6f * sin(phi);
        }
        revolution_area_volume(&p, 30, &area, &volume);
        check_area_volume(m, area, volume);
        geo_mesh_destroy(m);
    }
}

/* The torus of n slices and k tube segments has, by the discrete Pappus
 * theorem above, volume n sin(2π/n) · (k/2) r² sin(2π/k) · R: the tube's
 * regular k-gon (centroid at distance R) swept through n wedges. Since
 * sin x / x >= 1 - x²/6, it is below 2π²Rr² by a relative amount of at most
 * ((2π/n)² + (2π/k)²) / 6. */
static void test_torus_volume(void **state)
{
    (void)state;
    const double R = 1.5, r = 0.4;
    for (uint32_t n = 8; n <= 128; n *= 2) {
        uint32_t k = n / 2 + 1;
        geo_shape_options o = geo_shape_options_default();
        o.segments = n, o.rings = k, o.major_radius = (float)R, o.minor_radius = (float)r;
        geo_mesh *m = make(GEO_SHAPE_TORUS, &o);
        double v = geo_mesh_volume(m);
        double exact = n * sin(2 * PI / n) * 0.5 * k * r * r * sin(2 * PI / k) * R;
        assert_true(rel_err(v, exact) < 2e-6);
        double smooth = 2 * PI * PI * R * r * r;
        double deficit = (smooth - v) / smooth;
        double bound = (pow(2 * PI / n, 2) + pow(2 * PI / k, 2)) / 6;
        if (!(deficit > 0 && deficit <= bound))
            fail_msg("n=%u k=%u: volume %.9g vs 2π²Rr² %.9g: deficit %.3g, bound %.3g", n, k, v, smooth,
                     deficit, bound);
        /* Area: a band of n trapezoids has area n (a+b)/2 h with
         * (a+b)/2 = (ρi+ρj) sin(π/n) and h = sqrt(ℓ² - ((ρi-ρj) sin(π/n))²),
         * so ℓ (1 - (π/n)²) <= h <= ℓ; summed over the tube's k-gon (perimeter
         * 2kr sin(π/k), length-weighted mean radius R) this puts the area
         * below 4π²Rr by a relative amount of at most (7(π/n)² + (π/k)²) / 6. */
        double area = geo_mesh_area(m), smooth_area = 4 * PI * PI * R * r;
        double area_bound = (7 * pow(PI / n, 2) + pow(PI / k, 2)) / 6;
        double area_deficit = (smooth_area - area) / smooth_area;
        if (!(area_deficit > 0 && area_deficit <= area_bound))
            fail_msg("n=%u k=%u: area deficit %.3g, bound %.3g", n, k, area_deficit, area_bound);
        geo_mesh_destroy(m);
    }
}

static double max_edge(const geo_mesh *m)
{
    double best = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        for (int i = 0; i < 3; i++) {
            const float *a = m->positions + (size_t)c[i] * 3, *b = m->positions + (size_t)c[(i + 1) % 3] * 3;
            double d = 0;
            for (int k = 0; k < 3; k++)
                d += ((double)a[k] - b[k]) * ((double)a[k] - b[k]);
            best = d > best ? d : best;
        }
    }
    return sqrt(best);
}

/* Every vertex lies behind (or on) every face's plane: the mesh bounds a convex solid. */
static void assert_convex(const geo_mesh *m, double scale)
{
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        const float *a = m->positions + (size_t)c[0] * 3, *b = m->positions + (size_t)c[1] * 3,
                    *d = m->positions + (size_t)c[2] * 3;
        double e1[3], e2[3], n[3];
        for (int k = 0; k < 3; k++)
            e1[k] = (double)b[k] - a[k], e2[k] = (double)d[k] - a[k];
        n[0] = e1[1] * e2[2] - e1[2] * e2[1];
        n[1] = e1[2] * e2[0] - e1[0] * e2[2];
        n[2] = e1[0] * e2[1] - e1[1] * e2[0];
        double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            const float *p = m->positions + (size_t)v * 3;
            double s = 0;
            for (int k = 0; k < 3; k++)
                s += ((double)p[k] - a[k]) * n[k] / len;
            if (s > 1e-6 * scale)
                fail_msg("vertex %u is %.3g in front of face %u", v, s, f);
        }
    }
}

/* Bounds for a mesh inscribed in the sphere of radius r with edges no longer
 * than L. A point of a face is p = Σ λ_i v_i with |v_i| = r, and
 * |p|² = r² - Σ_{i<j} λ_i λ_j |v_i - v_j|² >= r² - L²/3 (Σ λ_i λ_j <= 1/3),
 * so the surface lies in the shell r_in = sqrt(r² - L²/3) <= |p| <= r. When
 * it bounds a convex solid, that solid contains the inner ball and lies in
 * the outer one, and area and volume are monotone under inclusion of convex
 * bodies: 4π r_in² <= A <= 4π r², 4/3 π r_in³ <= V <= 4/3 π r³. */
static void check_inscribed(const geo_mesh *m, double r, double L)
{
    double r_in = sqrt(r * r - L * L / 3), slack = 1 + 1e-6; /* float positions */
    double a = geo_mesh_area(m), v = geo_mesh_volume(m);
    double a_in = 4 * PI * r_in * r_in, a_out = 4 * PI * r * r;
    double v_in = 4.0 / 3 * PI * r_in * r_in * r_in, v_out = 4.0 / 3 * PI * r * r * r;
    if (!(a >= a_in / slack && a <= a_out * slack && v >= v_in / slack && v <= v_out * slack))
        fail_msg("area %.9g not in [%.9g, %.9g] or volume %.9g not in [%.9g, %.9g] (L = %.4g)", a, a_in, a_out,
                 v, v_in, v_out, L);
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        const float *p = m->positions + (size_t)i * 3;
        double len = sqrt((double)p[0] * p[0] + (double)p[1] * p[1] + (double)p[2] * p[2]);
        assert_true(fabs(len - r) <= 1e-6 * r);
    }
}

static void test_sphere_bounds(void **state)
{
    (void)state;
    const double r = 1.7;
    double previous_error = 0;
    for (uint32_t n = 8; n <= 128; n *= 2) {
        uint32_t rings = n / 2;
        geo_shape_options o = geo_shape_options_default();
        o.segments = n, o.rings = rings, o.radius = (float)r;
        geo_mesh *m = make(GEO_SHAPE_SPHERE, &o);
        /* The faces are planar isosceles trapezoids (triangles at the poles)
         * with parallel sides <= 2r sin(Δθ/2) and legs 2r sin(Δφ/2); by
         * Ptolemy their diagonal² = (product of parallel sides) + leg², so no
         * edge exceeds this L: */
        double a = 2 * r * sin(PI / n), b = 2 * r * sin(PI / (2 * rings));
        double L = sqrt(a * a + b * b);
        assert_true(max_edge(m) <= L * (1 + 1e-6));
        if (n <= 32)
            assert_convex(m, r);
        check_inscribed(m, r, L);
        /* second-order convergence: halving the cell size quarters the error */
        double error = 4.0 / 3 * PI * r * r * r - geo_mesh_volume(m);
        if (previous_error > 0) {
            double ratio = previous_error / error;
            if (ratio < 3.6 || ratio > 4.4)
                fail_msg("n=%u: volume error ratio %.3f, expected about 4", n, ratio);
        }
        previous_error = error;
        geo_mesh_destroy(m);
    }
}

static void test_icosphere(void **state)
{
    (void)state;
    const double r = 2.5;
    geo_shape_options o = geo_shape_options_default();
    o.radius = (float)r;
    o.level = GEO_SHAPE_LEVEL_ZERO;
    geo_mesh *m = make(GEO_SHAPE_ICOSPHERE, &o);
    /* the regular icosahedron of circumradius r: edge a = r / sin(2π/5) */
    double a = r / sin(2 * PI / 5);
    assert_true(rel_err(geo_mesh_area(m), 5 * sqrt(3.0) * a * a) < 2e-6);
    assert_true(rel_err(geo_mesh_volume(m), 5.0 / 12 * (3 + sqrt(5.0)) * a * a * a) < 2e-6);
    assert_true(rel_err(max_edge(m), a) < 1e-6);
    geo_mesh_destroy(m);

    double previous_edge = 2 * a;
    for (uint32_t level = 1; level <= 5; level++) {
        o.level = level;
        m = make(GEO_SHAPE_ICOSPHERE, &o);
        assert_int_equal(m->vertex_count, 10 * (1u << (2 * level)) + 2);
        double L = max_edge(m);
        assert_true(L < previous_edge); /* refinement shrinks the longest edge */
        previous_edge = L;
        if (level <= 3)
            assert_convex(m, r);
        check_inscribed(m, r, L);
        geo_mesh_destroy(m);
    }
}

static void test_box_and_grid(void **state)
{
    (void)state;
    for (int seams = 0; seams < 2; seams++) {
        geo_shape_options o = geo_shape_options_default();
        o.seams = seams;
        o.segments = 3;
        o.size[0] = 2.0f, o.size[1] = 0.5f, o.size[2] = 1.25f;
        geo_mesh *m = make(GEO_SHAPE_BOX, &o);
        assert_int_equal(m->vertex_count, seams ? 6 * 16 : 6 * 9 + 2);
        assert_true(rel_err(geo_mesh_volume(m), 2.0 * 0.5 * 1.25) < 1e-6);
        assert_true(rel_err(geo_mesh_area(m), 2 * (2.0 * 0.5 + 0.5 * 1.25 + 1.25 * 2.0)) < 1e-6);
        geo_bounds bb;
        geo_mesh_bounds(m, &bb);
        for (int k = 0; k < 3; k++) {
            assert_true(bb.min[k] == -0.5f * o.size[k]);
            assert_true(bb.max[k] == 0.5f * o.size[k]);
        }
        geo_mesh_destroy(m);

        o.segments = 4, o.rings = 7;
        m = make(GEO_SHAPE_GRID, &o);
        assert_int_equal(m->vertex_count, 5 * 8);
        assert_true(rel_err(geo_mesh_area(m), 2.0 * 0.5) < 1e-6);
        geo_mesh_destroy(m);
    }
    /* defaults: the unit cube with 24 vertices in the seam layout */
    geo_shape_options o = geo_shape_options_default();
    o.seams = true;
    geo_mesh *m = make(GEO_SHAPE_BOX, &o);
    assert_int_equal(m->vertex_count, 24);
    assert_int_equal(m->face_count, 12);
    assert_true(rel_err(geo_mesh_volume(m), 1.0) < 1e-7);
    geo_mesh_destroy(m);
}

/* ---- normals ----------------------------------------------------------- */

typedef struct pieces {
    int count;
    double n[3][3];
    bool apex; /* the cone's tip, where the surface has no normal */
} pieces;

static void unit(double *v)
{
    double l = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; k++)
        v[k] /= l;
}

static void add_piece(pieces *s, double x, double y, double z)
{
    double *n = s->n[s->count++];
    n[0] = x, n[1] = y, n[2] = z;
    unit(n);
}

/* The analytic normals of the smooth pieces of the shape's surface that
 * contain position p (one, or two or three on a crease). */
static pieces analytic(geo_shape_kind kind, const geo_shape_options *o, const float *pf)
{
    pieces s;
    memset(&s, 0, sizeof s);
    double p[3] = {pf[0], pf[1], pf[2]}, tol = 1e-5;
    double rho = sqrt(p[0] * p[0] + p[1] * p[1]);
    switch (kind) {
    case GEO_SHAPE_SPHERE:
    case GEO_SHAPE_ICOSPHERE: add_piece(&s, p[0], p[1], p[2]); break;
    case GEO_SHAPE_ELLIPSOID:
        add_piece(&s, p[0] / (o->radii[0] * o->radii[0]), p[1] / (o->radii[1] * o->radii[1]),
                  p[2] / (o->radii[2] * o->radii[2]));
        break;
    case GEO_SHAPE_TORUS: {
        double R = o->major_radius;
        add_piece(&s, p[0] - R * p[0] / rho, p[1] - R * p[1] / rho, p[2]);
        break;
    }
    case GEO_SHAPE_CYLINDER:
        if (fabs(rho - o->radius) < tol)
            add_piece(&s, p[0], p[1], 0);
        if (fabs(p[2] - 0.5 * o->height) < tol)
            add_piece(&s, 0, 0, 1);
        if (fabs(p[2] + 0.5 * o->height) < tol)
            add_piece(&s, 0, 0, -1);
        break;
    case GEO_SHAPE_CONE: {
        double h = o->height, r = o->radius, t = (p[2] + 0.5 * h) / h;
        if (rho < tol && fabs(t - 1) < tol) {
            s.apex = true;
            break;
        }
        if (fabs(rho - r * (1 - t)) < tol)
            add_piece(&s, h * p[0] / rho, h * p[1] / rho, r);
        if (fabs(p[2] + 0.5 * h) < tol)
            add_piece(&s, 0, 0, -1);
        break;
    }
    case GEO_SHAPE_BOX:
        for (int k = 0; k < 3; k++) {
            double e[3] = {0, 0, 0};
            e[k] = 1;
            if (fabs(p[k] - 0.5 * o->size[k]) < tol)
                add_piece(&s, e[0], e[1], e[2]);
            if (fabs(p[k] + 0.5 * o->size[k]) < tol)
                add_piece(&s, -e[0], -e[1], -e[2]);
        }
        break;
    case GEO_SHAPE_GRID: add_piece(&s, 0, 0, 1); break;
    }
    return s;
}

static double distance3(const double *a, const float *b)
{
    double d = 0;
    for (int k = 0; k < 3; k++)
        d += (a[k] - b[k]) * (a[k] - b[k]);
    return sqrt(d);
}

static void check_normals(geo_shape_kind kind, const geo_shape_options *o)
{
    geo_mesh *m = make(kind, o);
    const double tol = 2e-6;
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        const float *n = m->normals + (size_t)i * 3;
        double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
        if (fabs(len - 1) > tol)
            fail_msg("%s: vertex %u normal has length %.9g", geo_shape_kind_name(kind), i, len);
        pieces s = analytic(kind, o, m->positions + (size_t)i * 3);
        if (s.apex) {
            /* seams: each apex copy faces its slice (z = r / slant); welded: the axis */
            double nz = o->seams ? o->radius / sqrt(o->radius * o->radius + o->height * o->height) : 1.0;
            assert_true(fabs(n[2] - nz) < tol);
            continue;
        }
        assert_true(s.count >= 1);
        double err;
        if (o->seams) { /* the exact normal of the piece this copy belongs to */
            err = INFINITY;
            for (int k = 0; k < s.count; k++)
                err = fmin(err, distance3(s.n[k], n));
        } else { /* one vertex per position: the mean direction on a crease */
            double sum[3] = {0, 0, 0};
            for (int k = 0; k < s.count; k++)
                for (int j = 0; j < 3; j++)
                    sum[j] += s.n[k][j];
            unit(sum);
            err = distance3(sum, n);
        }
        if (err > 1e-5)
            fail_msg("%s%s: vertex %u (%g %g %g) normal (%g %g %g) is %.3g from the analytic one",
                     geo_shape_kind_name(kind), o->seams ? " (seams)" : "", i, m->positions[i * 3],
                     m->positions[i * 3 + 1], m->positions[i * 3 + 2], n[0], n[1], n[2], err);
    }
    /* winding and normals agree: every corner normal is on the face's outer side */
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        const float *p0 = m->positions + (size_t)c[0] * 3, *p1 = m->positions + (size_t)c[1] * 3,
                    *p2 = m->positions + (size_t)c[2] * 3;
        double e1[3], e2[3], g[3];
        for (int k = 0; k < 3; k++)
            e1[k] = (double)p1[k] - p0[k], e2[k] = (double)p2[k] - p0[k];
        g[0] = e1[1] * e2[2] - e1[2] * e2[1];
        g[1] = e1[2] * e2[0] - e1[0] * e2[2];
        g[2] = e1[0] * e2[1] - e1[1] * e2[0];
        for (int i = 0; i < 3; i++) {
            const float *n = m->normals + (size_t)c[i] * 3;
            if (!(g[0] * n[0] + g[1] * n[1] + g[2] * n[2] > 0))
                fail_msg("%s: face %u winds against its normals", geo_shape_kind_name(kind), f);
        }
    }
    geo_mesh_destroy(m);
}

/* With seams, each apex copy of the cone faces the middle of its slice: the
 * cone's normal at the mean direction of the face's two base corners. */
static void test_cone_apex_normals(void **state)
{
    (void)state;
    geo_shape_options o = geo_shape_options_default();
    o.seams = true;
    o.segments = 7, o.rings = 2, o.radius = 0.9f, o.height = 1.6f;
    geo_mesh *m = make(GEO_SHAPE_CONE, &o);
    uint32_t apex_faces = 0;
    double len = sqrt(0.9 * 0.9 + 1.6 * 1.6);
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        for (int i = 0; i < 3; i++) {
            const float *p = m->positions + (size_t)c[i] * 3;
            if (!(p[0] == 0 && p[1] == 0 && p[2] == 0.8f))
                continue;
            const float *a = m->positions + (size_t)c[(i + 1) % 3] * 3, *b = m->positions + (size_t)c[(i + 2) % 3] * 3;
            double theta = atan2((double)a[1] + b[1], (double)a[0] + b[0]);
            double want[3] = {1.6 * cos(theta) / len, 1.6 * sin(theta) / len, 0.9 / len};
            if (distance3(want, m->normals + (size_t)c[i] * 3) > 1e-5)
                fail_msg("apex of face %u: normal off its slice's middle", f);
            apex_faces++;
        }
    }
    assert_int_equal(apex_faces, 7);
    geo_mesh_destroy(m);
}

static void test_normals(void **state)
{
    (void)state;
    for (int seams = 0; seams < 2; seams++) {
        geo_shape_options o = geo_shape_options_default();
        o.seams = seams;
        o.segments = 24, o.rings = 9;
        o.radius = 1.3f;
        check_normals(GEO_SHAPE_SPHERE, &o);
        o.radii[0] = 2.0f, o.radii[1] = 1.0f, o.radii[2] = 0.4f;
        check_normals(GEO_SHAPE_ELLIPSOID, &o);
        o.major_radius = 1.5f, o.minor_radius = 0.5f;
        check_normals(GEO_SHAPE_TORUS, &o);
        o.height = 0.7f;
        o.rings = 3;
        check_normals(GEO_SHAPE_CYLINDER, &o);
        check_normals(GEO_SHAPE_CONE, &o);
        o.segments = 4;
        o.size[0] = 1.0f, o.size[1] = 2.0f, o.size[2] = 3.0f;
        check_normals(GEO_SHAPE_BOX, &o);
        check_normals(GEO_SHAPE_GRID, &o);
        o.level = 3;
        check_normals(GEO_SHAPE_ICOSPHERE, &o);
    }
}

/* ---- UVs --------------------------------------------------------------- */

static double uv_area(const geo_mesh *m, uint32_t f, double *min_u, double *max_u)
{
    const uint32_t *c = geo_mesh_face(m, f);
    const float *a = m->uvs + (size_t)c[0] * 2, *b = m->uvs + (size_t)c[1] * 2, *d = m->uvs + (size_t)c[2] * 2;
    *min_u = fmin(a[0], fmin(b[0], d[0]));
    *max_u = fmax(a[0], fmax(b[0], d[0]));
    return 0.5 * (((double)b[0] - a[0]) * ((double)d[1] - a[1]) - ((double)d[0] - a[0]) * ((double)b[1] - a[1]));
}

/* With seams, the UV triangles wind like the faces (no mirrored texture, no
 * face interpolating across the seam) and tile the chart: their total area
 * is the chart's, computed from the layout. */
static void check_uv_chart(geo_shape_kind kind, const geo_shape_options *o, double chart_area, double max_u)
{
    geo_mesh *m = make(kind, o);
    double total = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        double lo, hi, a = uv_area(m, f, &lo, &hi);
        if (!(a > 0) || lo < 0 || hi > max_u || hi - lo > 0.5)
            fail_msg("%s: face %u has UV area %g, u in [%g, %g]", geo_shape_kind_name(kind), f, a, lo, hi);
        total += a;
    }
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        float v = m->uvs[i * 2 + 1];
        assert_true(v >= 0 && v <= 1);
    }
    if (chart_area > 0 && rel_err(total, chart_area) > 1e-5)
        fail_msg("%s: UV area %.9g, expected %.9g", geo_shape_kind_name(kind), total, chart_area);
    geo_mesh_destroy(m);
}

static void test_uvs(void **state)
{
    (void)state;
    geo_shape_options o = geo_shape_options_default();
    o.seams = true;
    o.segments = 20, o.rings = 8;
    /* pole rows keep one triangle of each cell */
    check_uv_chart(GEO_SHAPE_SPHERE, &o, 1.0 - 1.0 / 8, 1.0);
    check_uv_chart(GEO_SHAPE_ELLIPSOID, &o, 1.0 - 1.0 / 8, 1.0);
    check_uv_chart(GEO_SHAPE_TORUS, &o, 1.0, 1.0);
    double disc = 0.5 * 20 * 0.25 * sin(2 * PI / 20); /* cap polygon in the circle of radius 1/2 */
    check_uv_chart(GEO_SHAPE_CYLINDER, &o, 1.0 + 2 * disc, 1.0);
    check_uv_chart(GEO_SHAPE_CONE, &o, 1.0 - 0.5 / 8 + disc, 1.0);
    o.segments = 3;
    check_uv_chart(GEO_SHAPE_BOX, &o, 6.0, 1.0);
    check_uv_chart(GEO_SHAPE_GRID, &o, 1.0, 1.0);
    o.level = 3;
    check_uv_chart(GEO_SHAPE_ICOSPHERE, &o, 0, 1.5);

    /* the default layout's UVs are still in the unit square */
    o = geo_shape_options_default();
    for (unsigned k = 0; k < GEO_SHAPE_KIND_COUNT; k++) {
        geo_mesh *m = make((geo_shape_kind)k, &o);
        for (uint32_t i = 0; i < m->vertex_count * 2; i++)
            assert_true(m->uvs[i] >= 0 && m->uvs[i] <= 1);
        geo_mesh_destroy(m);
    }
}

/* ---- options, limits, failures ----------------------------------------- */

typedef struct counting {
    size_t calls, live, fail_at;
} counting;

static void *count_alloc(void *user, size_t size)
{
    counting *c = user;
    if (c->calls++ == c->fail_at)
        return NULL;
    c->live++;
    return malloc(size);
}

static void *count_realloc(void *user, void *ptr, size_t old_size, size_t new_size)
{
    (void)old_size;
    counting *c = user;
    if (c->calls++ == c->fail_at)
        return NULL;
    void *p = realloc(ptr, new_size);
    if (p && !ptr)
        c->live++;
    return p;
}

static void count_free(void *user, void *ptr, size_t size)
{
    (void)size;
    counting *c = user;
    c->live--;
    free(ptr);
}

static void test_defaults_and_determinism(void **state)
{
    (void)state;
    geo_shape_options zero;
    memset(&zero, 0, sizeof zero);
    geo_shape_options def = geo_shape_options_default();
    assert_memory_equal(&zero, &def, sizeof zero);
    for (unsigned k = 0; k < GEO_SHAPE_KIND_COUNT; k++) {
        geo_shape_kind kind = (geo_shape_kind)k;
        geo_mesh *a = make(kind, NULL), *b = make(kind, &zero);
        assert_int_equal(a->vertex_count, b->vertex_count);
        assert_int_equal(a->face_count, b->face_count);
        assert_memory_equal(a->positions, b->positions, (size_t)a->vertex_count * 12);
        assert_memory_equal(a->normals, b->normals, (size_t)a->vertex_count * 12);
        assert_memory_equal(a->uvs, b->uvs, (size_t)a->vertex_count * 8);
        assert_memory_equal(a->indices, b->indices, (size_t)a->face_count * 12);
        geo_mesh_destroy(a);
        geo_mesh_destroy(b);
        geo_shape_kind back;
        assert_int_equal(geo_shape_kind_from_name(geo_shape_kind_name(kind), &back), GEO_OK);
        assert_int_equal(back, kind);
    }
    geo_shape_kind unused = GEO_SHAPE_BOX;
    assert_int_equal(geo_shape_kind_from_name("teapot", &unused), GEO_ERR_INVALID_ARGUMENT);
    assert_int_equal(unused, GEO_SHAPE_BOX); /* left alone */
    assert_non_null(strstr(geo_last_error(), "'teapot'"));
    assert_non_null(strstr(geo_last_error(), "sphere, icosphere, ellipsoid, torus, cone, cylinder, box or grid"));
    /* the documented defaults */
    geo_mesh *m = make(GEO_SHAPE_SPHERE, NULL);
    assert_int_equal(m->vertex_count, 32 * 15 + 2);
    geo_mesh_destroy(m);
    m = make(GEO_SHAPE_ICOSPHERE, NULL);
    assert_int_equal(m->vertex_count, 642);
    geo_mesh_destroy(m);
    m = make(GEO_SHAPE_TORUS, NULL);
    assert_int_equal(m->vertex_count, 48 * 24);
    geo_mesh_destroy(m);
}

static void expect_failure(geo_shape_kind kind, const geo_shape_options *o, geo_status want, const char *word)
{
    counting c = {0, 0, (size_t)-1};
    geo_allocator al = {count_alloc, count_realloc, count_free, &c};
    geo_shape_options with = *o;
    with.allocator = &al;
    geo_mesh *m = (geo_mesh *)&c; /* must be reset to NULL */
    geo_status s = geo_shape_create(kind, &with, &m);
    if (s != want || m != NULL || !strstr(geo_last_error(), word))
        fail_msg("%s: got %s '%s', expected %s mentioning '%s'", geo_shape_kind_name(kind), geo_status_name(s),
                 geo_last_error(), geo_status_name(want), word);
    assert_int_equal(c.calls, 0); /* rejected before allocating anything */
}

static void test_invalid_and_limits(void **state)
{
    (void)state;
    geo_shape_options o = geo_shape_options_default();
    o.segments = 2;
    expect_failure(GEO_SHAPE_SPHERE, &o, GEO_ERR_INVALID_ARGUMENT, "segments");
    expect_failure(GEO_SHAPE_TORUS, &o, GEO_ERR_INVALID_ARGUMENT, "segments");
    expect_failure(GEO_SHAPE_CYLINDER, &o, GEO_ERR_INVALID_ARGUMENT, "segments");
    o.segments = 8, o.rings = 1;
    expect_failure(GEO_SHAPE_SPHERE, &o, GEO_ERR_INVALID_ARGUMENT, "rings");
    o.rings = 2;
    expect_failure(GEO_SHAPE_TORUS, &o, GEO_ERR_INVALID_ARGUMENT, "rings");
    o = geo_shape_options_default();
    o.radius = -1.0f;
    expect_failure(GEO_SHAPE_SPHERE, &o, GEO_ERR_INVALID_ARGUMENT, "radius");
    o.radius = NAN;
    expect_failure(GEO_SHAPE_CONE, &o, GEO_ERR_INVALID_ARGUMENT, "radius");
    o.radius = INFINITY;
    expect_failure(GEO_SHAPE_ICOSPHERE, &o, GEO_ERR_INVALID_ARGUMENT, "radius");
    o = geo_shape_options_default();
    o.height = -2.0f;
    expect_failure(GEO_SHAPE_CYLINDER, &o, GEO_ERR_INVALID_ARGUMENT, "height");
    o = geo_shape_options_default();
    o.radii[1] = NAN;
    expect_failure(GEO_SHAPE_ELLIPSOID, &o, GEO_ERR_INVALID_ARGUMENT, "radii");
    o = geo_shape_options_default();
    o.major_radius = 1.0f, o.minor_radius = 1.0f;
    expect_failure(GEO_SHAPE_TORUS, &o, GEO_ERR_INVALID_ARGUMENT, "minor");
    o.major_radius = 3e38f, o.minor_radius = 2e38f;
    expect_failure(GEO_SHAPE_TORUS, &o, GEO_ERR_INVALID_ARGUMENT, "overflow");
    o = geo_shape_options_default();
    o.size[2] = -1.0f;
    expect_failure(GEO_SHAPE_BOX, &o, GEO_ERR_INVALID_ARGUMENT, "size");
    expect_failure((geo_shape_kind)99, &o, GEO_ERR_INVALID_ARGUMENT, "unknown");

    /* huge requests fail before allocating */
    o = geo_shape_options_default();
    o.segments = UINT32_MAX;
    expect_failure(GEO_SHAPE_SPHERE, &o, GEO_ERR_LIMIT, "segments");
    expect_failure(GEO_SHAPE_BOX, &o, GEO_ERR_LIMIT, "segments");
    o.segments = 100000, o.rings = 100000;
    expect_failure(GEO_SHAPE_SPHERE, &o, GEO_ERR_LIMIT, "vertices");
    expect_failure(GEO_SHAPE_TORUS, &o, GEO_ERR_LIMIT, "vertices");
    expect_failure(GEO_SHAPE_GRID, &o, GEO_ERR_LIMIT, "vertices");
    o.rings = 0;
    expect_failure(GEO_SHAPE_BOX, &o, GEO_ERR_LIMIT, "vertices");
    o = geo_shape_options_default();
    o.level = 11;
    expect_failure(GEO_SHAPE_ICOSPHERE, &o, GEO_ERR_LIMIT, "vertices");
    o.level = 16;
    expect_failure(GEO_SHAPE_ICOSPHERE, &o, GEO_ERR_LIMIT, "level");
    o.level = 1000;
    expect_failure(GEO_SHAPE_ICOSPHERE, &o, GEO_ERR_LIMIT, "level");
    o = geo_shape_options_default();
    o.max_vertices = 100;
    expect_failure(GEO_SHAPE_SPHERE, &o, GEO_ERR_LIMIT, "100");
    /* sample points that round to one float position cannot make a watertight mesh */
    o = geo_shape_options_default();
    o.radius = 1e-44f;
    geo_mesh *tiny = NULL;
    assert_int_equal(geo_shape_create(GEO_SHAPE_SPHERE, &o, &tiny), GEO_ERR_INVALID_ARGUMENT);
    assert_null(tiny);
    assert_non_null(strstr(geo_last_error(), "precision"));
    o = geo_shape_options_default();
    /* the icosphere's seam copies count too */
    o.max_vertices = 642;
    o.seams = true;
    geo_mesh *m = NULL;
    assert_int_equal(geo_shape_create(GEO_SHAPE_ICOSPHERE, &o, &m), GEO_ERR_LIMIT);
    assert_null(m);
    o.seams = false;
    m = make(GEO_SHAPE_ICOSPHERE, &o);
    geo_mesh_destroy(m);
}

static void test_allocation_failures(void **state)
{
    (void)state;
    static const geo_shape_kind kinds[] = {GEO_SHAPE_SPHERE, GEO_SHAPE_ICOSPHERE, GEO_SHAPE_CYLINDER,
                                           GEO_SHAPE_BOX};
    for (size_t k = 0; k < sizeof kinds / sizeof kinds[0]; k++)
        for (int seams = 0; seams < 2; seams++) {
            for (size_t fail_at = 0;; fail_at++) {
                counting c = {0, 0, fail_at};
                geo_allocator al = {count_alloc, count_realloc, count_free, &c};
                geo_shape_options o = geo_shape_options_default();
                o.allocator = &al;
                o.seams = seams;
                o.segments = 8;
                o.level = 2;
                geo_mesh *m = NULL;
                geo_status s = geo_shape_create(kinds[k], &o, &m);
                if (s == GEO_OK) {
                    geo_mesh_destroy(m);
                    assert_int_equal(c.live, 0);
                    assert_true(fail_at > 0);
                    break;
                }
                assert_int_equal(s, GEO_ERR_OUT_OF_MEMORY);
                assert_null(m);
                assert_int_equal(c.live, 0); /* nothing leaked */
                assert_true(fail_at < 1000);
            }
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_topology),
        cmocka_unit_test(test_parameter_sweep),
        cmocka_unit_test(test_open_ends),
        cmocka_unit_test(test_revolution_exact),
        cmocka_unit_test(test_torus_volume),
        cmocka_unit_test(test_sphere_bounds),
        cmocka_unit_test(test_icosphere),
        cmocka_unit_test(test_box_and_grid),
        cmocka_unit_test(test_normals),
        cmocka_unit_test(test_cone_apex_normals),
        cmocka_unit_test(test_uvs),
        cmocka_unit_test(test_defaults_and_determinism),
        cmocka_unit_test(test_invalid_and_limits),
        cmocka_unit_test(test_allocation_failures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
