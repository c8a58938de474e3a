/* Fractals (§9.1-9.5): Koch curves, graftal trees, escape-time sets and the
 * box-counting dimension. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/fractal.h"
#include "geo/io.h"
#include "geo/vecmath.h"
#include "internal/error.h"
#include "internal/growable.h"
#include "internal/memory_limit.h"
#include "internal/output.h"

/* ---- Koch curve ----------------------------------------------------------- */

/* DrawKoch of §9.2, iteratively: each segment p1-p2 becomes p1 p3 p4 p5 p2,
 * p4 being the apex of the equilateral bump over the middle third. */
static void koch_segment(double ax, double ay, double bx, double by, uint32_t depth, float *xy, uint32_t *n)
{
    if (depth == 0) {
        xy[2 * *n] = (float)ax;
        xy[2 * *n + 1] = (float)ay;
        (*n)++;
        return;
    }
    double dx = (bx - ax) / 3.0, dy = (by - ay) / 3.0;
    double p3x = ax + dx, p3y = ay + dy, p5x = ax + 2 * dx, p5y = ay + 2 * dy;
    const double h = 0.86602540378443865; /* sin 60 */
    double p4x = p3x + 0.5 * dx - h * dy, p4y = p3y + 0.5 * dy + h * dx;
    koch_segment(ax, ay, p3x, p3y, depth - 1, xy, n);
    koch_segment(p3x, p3y, p4x, p4y, depth - 1, xy, n);
    koch_segment(p4x, p4y, p5x, p5y, depth - 1, xy, n);
    koch_segment(p5x, p5y, bx, by, depth - 1, xy, n);
}

uint64_t geo_fractal_koch_bytes(uint32_t depth, bool snowflake)
{
    if (depth > GEO_KOCH_MAX_DEPTH)
        return UINT64_MAX;
    uint64_t count = ((uint64_t)1 << (2 * depth)) * (snowflake ? 3 : 1) + 1;
    /* xy scratch and line indices, then positions, the line's indices again and its offsets (doubled as they grow) */
    return count * (8 + 4) + count * 12 + count * 4 * 2 + 64;
}

geo_status geo_fractal_koch(uint32_t depth, bool snowflake, geo_mesh **out)
{
    *out = NULL;
    if (depth > GEO_KOCH_MAX_DEPTH)
        return geo_fail(GEO_ERR_LIMIT, "koch: depth %u exceeds %u", depth, GEO_KOCH_MAX_DEPTH);
    uint32_t per_side = 1u << (2 * depth), sides = snowflake ? 3 : 1;
    uint32_t count = per_side * sides + 1;
    float *xy = malloc((size_t)count * 2 * sizeof(float));
    uint32_t *idx = malloc((size_t)count * sizeof(uint32_t));
    geo_mesh *m = NULL;
    geo_status s = xy && idx ? geo_mesh_create(NULL, &m) : geo_fail_oom();
    if (!s) {
        uint32_t n = 0;
        if (snowflake) {
            /* Initiator: a triangle traversed clockwise so the bumps point outwards. */
            const double g[4][2] = {{0.0, 0.0}, {0.5, 0.86602540378443865}, {1.0, 0.0}, {0.0, 0.0}};
            for (int k = 0; k < 3; k++)
                koch_segment(g[k][0], g[k][1], g[k + 1][0], g[k + 1][1], depth, xy, &n);
            xy[2 * n] = 0.0f;
            xy[2 * n + 1] = 0.0f;
        } else {
            koch_segment(0.0, 0.0, 1.0, 0.0, depth, xy, &n);
            xy[2 * n] = 1.0f;
            xy[2 * n + 1] = 0.0f;
        }
        uint32_t first, verts = snowflake ? count - 1 : count;
        s = geo_mesh_add_vertices(m, verts, &first);
        for (uint32_t i = 0; !s && i < verts; i++) {
            m->positions[3 * i] = xy[2 * i];
            m->positions[3 * i + 1] = xy[2 * i + 1];
            m->positions[3 * i + 2] = 0.0f;
        }
        for (uint32_t i = 0; i < count; i++)
            idx[i] = snowflake && i == count - 1 ? 0 : i;
        if (!s)
            s = geo_mesh_add_line(m, idx, count);
    }
    free(xy);
    free(idx);
    if (s) {
        geo_mesh_destroy(m);
        return s;
    }
    *out = m;
    return GEO_OK;
}

/* ---- trees ---------------------------------------------------------------- */

static inline uint64_t splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* Uniform in [-1, 1). */
static inline float jitter(uint64_t *state)
{
    return (float)(int32_t)(uint32_t)(splitmix64(state) >> 32) * (1.0f / 2147483648.0f);
}

typedef struct tree_builder {
    geo_tree_options o;
    geo_mesh *m;
    geo_tree_stats stats;
    uint64_t rng;
    float leaf_size;
} tree_builder;

/* Any unit vector perpendicular to d. */
static geo_vec3 perpendicular(geo_vec3 d)
{
    geo_vec3 a = fabsf(d.x) < 0.9f ? geo_v3(1, 0, 0) : geo_v3(0, 1, 0);
    return geo_v3_normalize(geo_v3_cross(d, a));
}

static geo_status add_vertex_n(geo_mesh *m, geo_vec3 p, geo_vec3 n, uint32_t *index)
{
    geo_status s = geo_mesh_add_vertex(m, p.x, p.y, p.z, index);
    if (!s)
        geo_v3_store(n, m->normals + (size_t)*index * 3);
    return s;
}

/* A tapered generalised cylinder from `base` along `dir` (unit) over `length`. */
static geo_status add_branch(tree_builder *b, geo_vec3 base, geo_vec3 dir, float length, float r0, float r1)
{
    const uint32_t k = b->o.sides;
    geo_vec3 u = perpendicular(dir), v = geo_v3_cross(dir, u);
    geo_vec3 tip = geo_v3_add(base, geo_v3_scale(dir, length));
    uint32_t first = b->m->vertex_count;
    geo_status s = GEO_OK;
    for (uint32_t ring = 0; ring < 2 && !s; ring++)
        for (uint32_t i = 0; i < k && !s; i++) {
            float a = 6.2831853f * (float)i / (float)k;
            geo_vec3 radial = geo_v3_add(geo_v3_scale(u, cosf(a)), geo_v3_scale(v, sinf(a)));
            geo_vec3 p = geo_v3_add(ring ? tip : base, geo_v3_scale(radial, ring ? r1 : r0));
            uint32_t idx;
            s = add_vertex_n(b->m, p, radial, &idx);
        }
    for (uint32_t i = 0; i < k && !s; i++) {
        uint32_t j = (i + 1) % k;
        uint32_t t[6] = {first + i, first + j, first + k + j, first + i, first + k + j, first + k + i};
        s = geo_mesh_add_faces(b->m, t, 2, 3);
    }
    b->stats.branches++;
    return s;
}

static geo_status add_leaf(tree_builder *b, geo_vec3 at, geo_vec3 dir)
{
    geo_vec3 side = geo_v3_scale(perpendicular(dir), 0.5f * b->leaf_size);
    geo_vec3 up = geo_v3_scale(dir, b->leaf_size);
    geo_vec3 n = geo_v3_normalize(geo_v3_cross(side, up));
    geo_vec3 p[4] = {geo_v3_sub(at, side), geo_v3_add(at, side), geo_v3_add(geo_v3_add(at, side), up),
                     geo_v3_add(geo_v3_sub(at, side), up)};
    uint32_t first = b->m->vertex_count, idx;
    geo_status s = GEO_OK;
    for (int i = 0; i < 4 && !s; i++)
        s = add_vertex_n(b->m, p[i], n, &idx);
    uint32_t t[6] = {first, first + 1, first + 2, first, first + 2, first + 3};
    if (!s)
        s = geo_mesh_add_faces(b->m, t, 2, 3);
    b->stats.leaves++;
    return s;
}

/* Rotates v about the unit axis by `radians` (Rodrigues). */
static geo_vec3 rotate(geo_vec3 v, geo_vec3 axis, float radians)
{
    float c = cosf(radians), s = sinf(radians);
    return geo_v3_add(geo_v3_add(geo_v3_scale(v, c), geo_v3_scale(geo_v3_cross(axis, v), s)),
                      geo_v3_scale(axis, geo_v3_dot(axis, v) * (1.0f - c)));
}

typedef struct branch_task {
    geo_vec3 base, dir;
    float length, radius;
    uint32_t level;
} branch_task;

static geo_status grow(tree_builder *b, branch_task t, uint32_t *budget)
{
    if (t.level == b->o.depth && !b->o.no_leaves)
        return add_leaf(b, t.base, t.dir);
    if (*budget == 0)
        return geo_fail(GEO_ERR_LIMIT, "tree: too many branches");
    (*budget)--;
    float r1 = t.radius * b->o.radius_ratio;
    geo_status s = add_branch(b, t.base, t.dir, t.length, t.radius, r1);
    if (s || t.level == b->o.depth)
        return s;
    geo_vec3 tip = geo_v3_add(t.base, geo_v3_scale(t.dir, t.length));
    geo_vec3 u = perpendicular(t.dir);
    float phase = 3.14159265f * jitter(&b->rng), rnd = b->o.randomness;
    float spread = b->o.spread_degrees * 3.14159265f / 180.0f;
    for (uint32_t i = 0; i < b->o.branches && !s; i++) {
        float azimuth = phase + 6.2831853f * (float)i / (float)b->o.branches + rnd * jitter(&b->rng);
        geo_vec3 axis = rotate(u, t.dir, azimuth);
        float angle = spread * (1.0f + rnd * jitter(&b->rng));
        geo_vec3 d = geo_v3_normalize(rotate(t.dir, axis, angle));
        /* A slight pull upwards, as light does to real branches. */
        d = geo_v3_normalize(geo_v3_add(d, geo_v3(0.0f, 0.15f, 0.0f)));
        branch_task c = {tip, d, t.length * b->o.length_ratio * (1.0f + 0.5f * rnd * jitter(&b->rng)), r1,
                         t.level + 1};
        s = grow(b, c, budget);
    }
    return s;
}

/* The options with their defaults filled in; their ranges, the part count
 * and the mesh's bytes checked. */
static geo_status tree_resolve(const geo_tree_options *options, geo_tree_options *out)
{
    tree_builder b;
    memset(&b, 0, sizeof b);
    if (options)
        b.o = *options;
    if (b.o.depth == 0) b.o.depth = 6;
    if (b.o.branches == 0) b.o.branches = 3;
    if (b.o.length_ratio == 0.0f) b.o.length_ratio = 0.72f;
    if (b.o.radius_ratio == 0.0f) b.o.radius_ratio = 0.65f;
    if (b.o.spread_degrees == 0.0f) b.o.spread_degrees = 32.0f;
    if (b.o.randomness == 0.0f) b.o.randomness = 0.3f;
    if (b.o.randomness < 0.0f) b.o.randomness = 0.0f;
    if (b.o.sides == 0) b.o.sides = 6;
    if (b.o.depth > 12 || b.o.branches > 8 || b.o.sides < 3 || b.o.sides > 64 ||
        !(b.o.length_ratio > 0.0f && b.o.length_ratio <= 1.0f) || !(b.o.radius_ratio > 0.0f && b.o.radius_ratio <= 1.0f) ||
        !(b.o.spread_degrees > 0.0f && b.o.spread_degrees < 180.0f) || !(b.o.randomness <= 1.0f) ||
        !(b.o.leaf_size >= 0.0f && b.o.leaf_size < 100.0f))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "tree: option out of range (depth <= 12, branches <= 8, sides 3..64, "
                                                  "ratios in (0, 1], spread in (0, 180), randomness <= 1)");
    double total = 0.0, level_count = 1.0;
    for (uint32_t l = 0; l <= b.o.depth; l++, level_count *= b.o.branches)
        total += level_count;
    if (total > 2e6)
        return geo_fail(GEO_ERR_LIMIT, "tree: %u levels of %u branches make %.0f parts (limit 2e6)", b.o.depth,
                        b.o.branches, total);
    /* Every part but the leaves is a cylinder of 2 * sides vertices (position
     * and normal) and 2 * sides triangles, a leaf 4 vertices and 2
     * triangles; the mesh grows by doubling, so it may hold twice that. */
    uint64_t tips = 1, parts = 0;
    for (uint32_t l = 0; l < b.o.depth; l++, tips *= b.o.branches)
        parts += tips;
    uint64_t branches = b.o.no_leaves ? parts + tips : parts, leaves = b.o.no_leaves ? 0 : tips;
    uint64_t verts = branches * 2 * b.o.sides + leaves * 4, tris = branches * 2 * b.o.sides + leaves * 2;
    char v[32], t[32];
    geo_status s = geo_check_memory(2 * (verts * 24 + tris * 16), b.o.memory_limit,
                                    "tree: %u levels of %u branches with %u sides would make %s vertices and %s "
                                    "triangles",
                                    b.o.depth, b.o.branches, b.o.sides, geo_count_text(verts, v, sizeof v),
                                    geo_count_text(tris, t, sizeof t));
    if (s)
        return s;
    *out = b.o;
    return GEO_OK;
}

geo_status geo_fractal_tree_check(const geo_tree_options *options)
{
    geo_tree_options o;
    return tree_resolve(options, &o);
}

geo_status geo_fractal_tree(const geo_tree_options *options, geo_mesh **out, geo_tree_stats *stats)
{
    *out = NULL;
    tree_builder b;
    memset(&b, 0, sizeof b);
    geo_status s = tree_resolve(options, &b.o);
    if (s)
        return s;
    b.rng = (uint64_t)b.o.seed * 0x9E3779B97F4A7C15ull + 1;
    float last = powf(b.o.length_ratio, (float)(b.o.depth - 1));
    b.leaf_size = b.o.leaf_size > 0.0f ? b.o.leaf_size : 0.6f * last;
    s = geo_mesh_create(NULL, &b.m);
    if (!s)
        s = geo_mesh_enable_attributes(b.m, GEO_ATTR_NORMAL);
    uint32_t budget = 2000000;
    branch_task trunk = {geo_v3(0, 0, 0), geo_v3(0, 1, 0), 1.0f, 0.05f, 0};
    if (!s)
        s = grow(&b, trunk, &budget);
    if (s) {
        geo_mesh_destroy(b.m);
        return s;
    }
    if (stats)
        *stats = b.stats;
    *out = b.m;
    return GEO_OK;
}

/* ---- Mandelbrot and Julia ---------------------------------------------------- */

/* The options with their defaults filled in, checked. */
static geo_status escape_resolve(const geo_escape_options *options, geo_escape_options *out)
{
    geo_escape_options o;
    if (options)
        o = *options;
    else
        memset(&o, 0, sizeof o);
    if (o.width == 0) o.width = 800;
    if (o.height == 0) o.height = 600;
    if (o.max_iterations == 0) o.max_iterations = 256;
    if (o.radius == 0.0) o.radius = 2.0;
    if (o.scale == 0.0) {
        o.scale = o.julia ? 3.2 : 3.5;
        if (!o.julia && o.center[0] == 0.0 && o.center[1] == 0.0)
            o.center[0] = -0.6;
    }
    if (!(o.scale > 0.0 && isfinite(o.scale)) || !(o.radius >= 2.0 && o.radius < 1e6) || o.max_iterations > 1000000 ||
        !isfinite(o.center[0]) || !isfinite(o.center[1]) || !isfinite(o.c[0]) || !isfinite(o.c[1]))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "escape set: scale > 0, radius >= 2, iterations <= 1e6, finite values");
    /* the RGB image, a row of the writer's, and the PNG writer's own state
     * (libpng's and zlib's buffers: under 1 MiB) */
    uint64_t bytes = (uint64_t)o.width * o.height * 3 + (uint64_t)o.width * 6 + (1u << 20);
    geo_status s = geo_check_memory(bytes, o.memory_limit, "%s: a %ux%u RGB image", o.julia ? "julia" : "mandelbrot",
                                    o.width, o.height);
    if (s)
        return s;
    *out = o;
    return GEO_OK;
}

geo_status geo_fractal_escape_check(const geo_escape_options *options)
{
    geo_escape_options o;
    return escape_resolve(options, &o);
}

geo_status geo_fractal_escape(const geo_escape_options *options, geo_image **out, geo_escape_stats *stats)
{
    *out = NULL;
    geo_escape_options o;
    memset(&o, 0, sizeof o);
    geo_status s = escape_resolve(options, &o);
    if (s)
        return s;
    geo_image *im;
    s = geo_image_create(NULL, o.width, o.height, 3, GEO_PIXEL_U8, o.memory_limit, &im);
    if (s)
        return s;
    const double step = o.scale / o.width, r2 = o.radius * o.radius;
    uint64_t inside = 0;
    for (uint32_t y = 0; y < o.height; y++) {
        uint8_t *row = geo_image_row(im, y);
        double ci = o.center[1] + ((double)o.height / 2.0 - y - 0.5) * step;
        for (uint32_t x = 0; x < o.width; x++) {
            double cr = o.center[0] + ((double)x + 0.5 - o.width / 2.0) * step;
            double zr = o.julia ? cr : 0.0, zi = o.julia ? ci : 0.0;
            double kr = o.julia ? o.c[0] : cr, ki = o.julia ? o.c[1] : ci;
            uint32_t i = 0;
            double m2 = zr * zr + zi * zi;
            while (i < o.max_iterations && m2 <= r2) {
                double t = zr * zr - zi * zi + kr;
                zi = 2.0 * zr * zi + ki;
                zr = t;
                m2 = zr * zr + zi * zi;
                i++;
            }
            uint8_t *p = row + 3 * x;
            if (m2 <= r2) {
                p[0] = p[1] = p[2] = 0;
                inside++;
                continue;
            }
            /* Smooth iteration count: i + 1 - log2(log|z|), then a cosine palette. */
            double mu = (double)i + 1.0 - log2(log(sqrt(m2)) > 1e-300 ? log(sqrt(m2)) : 1e-300);
            double t = 0.05 * mu;
            for (int k = 0; k < 3; k++) {
                double v = 0.5 + 0.5 * cos(6.283185307179586 * (t + 0.15 * k + 0.55));
                p[k] = (uint8_t)(v * 255.0 + 0.5);
            }
        }
    }
    if (stats)
        stats->inside_fraction = (double)inside / ((double)o.width * o.height);
    *out = im;
    return GEO_OK;
}

/* ---- box counting ---------------------------------------------------------------- */

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static uint64_t count_unique(uint64_t *keys, size_t n)
{
    if (n == 0)
        return 0;
    qsort(keys, n, sizeof *keys, cmp_u64);
    uint64_t u = 1;
    for (size_t i = 1; i < n; i++)
        u += keys[i] != keys[i - 1];
    return u;
}

static geo_status fit_dimension(const double *log_inv_s, const double *log_n, uint32_t scales,
                                geo_dimension_stats *out)
{
    if (scales < 3)
        return geo_fail(GEO_ERR_INVALID_DATA, "dimension: too few box sizes (%u); the set is too small", scales);
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (uint32_t i = 0; i < scales; i++) {
        sx += log_inv_s[i];
        sy += log_n[i];
        sxx += log_inv_s[i] * log_inv_s[i];
        sxy += log_inv_s[i] * log_n[i];
    }
    double den = scales * sxx - sx * sx;
    out->dimension = (scales * sxy - sx * sy) / den;
    out->scales = scales;
    return GEO_OK;
}

geo_status geo_fractal_dimension_lines(const geo_mesh *m, geo_dimension_stats *out)
{
    memset(out, 0, sizeof *out);
    /* Collect segments: polylines, else face edges. */
    uint64_t segs = 0;
    for (uint32_t l = 0; l < m->line_count; l++)
        segs += m->line_offsets[l + 1] - m->line_offsets[l] - 1;
    bool faces = segs == 0;
    if (faces)
        segs = m->face_count ? m->face_offsets[m->face_count] : 0;
    if (segs == 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "dimension: the mesh has no lines or faces");
    if (segs > 50000000)
        return geo_fail(GEO_ERR_LIMIT, "dimension: %llu segments exceed 5e7", (unsigned long long)segs);
    uint32_t *pairs = malloc((size_t)segs * 2 * sizeof(uint32_t));
    if (!pairs)
        return geo_fail_oom();
    size_t n = 0;
    if (!faces) {
        for (uint32_t l = 0; l < m->line_count; l++)
            for (uint32_t i = m->line_offsets[l]; i + 1 < m->line_offsets[l + 1]; i++) {
                pairs[2 * n] = m->line_indices[i];
                pairs[2 * n + 1] = m->line_indices[i + 1];
                n++;
            }
    } else {
        for (uint32_t f = 0; f < m->face_count; f++) {
            uint32_t k = geo_mesh_face_size(m, f);
            const uint32_t *c = geo_mesh_face(m, f);
            for (uint32_t i = 0; i < k; i++) {
                pairs[2 * n] = c[i];
                pairs[2 * n + 1] = c[(i + 1) % k];
                n++;
            }
        }
    }
    double minx = INFINITY, miny = INFINITY, maxx = -INFINITY, maxy = -INFINITY, total = 0.0;
    for (size_t i = 0; i < n; i++) {
        const float *a = m->positions + 3 * (size_t)pairs[2 * i], *b = m->positions + 3 * (size_t)pairs[2 * i + 1];
        if (!isfinite(a[0]) || !isfinite(a[1]) || !isfinite(b[0]) || !isfinite(b[1])) {
            free(pairs);
            return geo_fail(GEO_ERR_INVALID_DATA, "dimension: non-finite vertex position");
        }
        minx = fmin(minx, fmin(a[0], b[0]));
        maxx = fmax(maxx, fmax(a[0], b[0]));
        miny = fmin(miny, fmin(a[1], b[1]));
        maxy = fmax(maxy, fmax(a[1], b[1]));
        total += hypot((double)b[0] - a[0], (double)b[1] - a[1]);
    }
    double extent = fmax(maxx - minx, maxy - miny), mean_seg = total / (double)n;
    if (!(extent > 0.0) || !(mean_seg > 0.0)) {
        free(pairs);
        return geo_fail(GEO_ERR_INVALID_DATA, "dimension: the lines have no extent");
    }
    /* Box sizes in steps of 2^(1/4), from a quarter of the extent down to
     * the mean segment length: the dense steps average out the log-periodic
     * wobble of N(s) that a self-similar set shows against a binary grid. */
    double log_inv_s[64], log_n[64];
    uint32_t scales = 0;
    geo_status st = GEO_OK;
    for (double s = extent / 4.0; s >= mean_seg && scales < 64; s /= 1.189207115002721) {
        /* Mark the boxes along every segment, sampled at s/8 steps. */
        size_t cap = 0;
        for (size_t i = 0; i < n; i++) {
            const float *a = m->positions + 3 * (size_t)pairs[2 * i], *b = m->positions + 3 * (size_t)pairs[2 * i + 1];
            cap += (size_t)(hypot((double)b[0] - a[0], (double)b[1] - a[1]) / (s / 8.0)) + 2;
        }
        if (cap > 400000000u) {
            st = geo_fail(GEO_ERR_LIMIT, "dimension: too many samples");
            break;
        }
        uint64_t *keys = malloc(cap * sizeof *keys);
        if (!keys) {
            st = geo_fail_oom();
            break;
        }
        size_t k = 0;
        for (size_t i = 0; i < n; i++) {
            const float *a = m->positions + 3 * (size_t)pairs[2 * i], *b = m->positions + 3 * (size_t)pairs[2 * i + 1];
            double len = hypot((double)b[0] - a[0], (double)b[1] - a[1]);
            size_t steps = (size_t)(len / (s / 8.0)) + 1;
            for (size_t j = 0; j <= steps && k < cap; j++) {
                double t = (double)j / (double)steps;
                double x = a[0] + (b[0] - a[0]) * t - minx, y = a[1] + (b[1] - a[1]) * t - miny;
                keys[k++] = (uint64_t)(x / s) << 32 | (uint64_t)(y / s);
            }
        }
        uint64_t boxes = count_unique(keys, k);
        free(keys);
        log_inv_s[scales] = log(1.0 / s);
        log_n[scales] = log((double)boxes);
        if (scales == 0)
            out->largest_box = s;
        out->smallest_box = s;
        scales++;
    }
    free(pairs);
    if (st)
        return st;
    return fit_dimension(log_inv_s, log_n, scales, out);
}

static double luminance(const geo_image *im, uint32_t x, uint32_t y)
{
    const char *row = geo_image_row(im, y);
    uint32_t c = im->channels >= 3 ? 3 : 1;
    double sum = 0.0;
    for (uint32_t k = 0; k < c; k++) {
        size_t i = (size_t)x * im->channels + k;
        double v = im->type == GEO_PIXEL_U8 ? ((const uint8_t *)row)[i] / 255.0
                   : im->type == GEO_PIXEL_U16 ? ((const uint16_t *)(const void *)row)[i] / 65535.0
                                               : ((const float *)(const void *)row)[i];
        sum += v;
    }
    return sum / c;
}

geo_status geo_fractal_dimension_image(const geo_image *im, bool invert, geo_dimension_stats *out)
{
    memset(out, 0, sizeof *out);
    uint32_t w = im->width, h = im->height, side = w < h ? w : h;
    uint8_t *mask = malloc((size_t)w * h);
    if (!mask)
        return geo_fail_oom();
    uint64_t any = 0;
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            double l = luminance(im, x, y);
            bool fg = invert ? l > 0.5 : l < 0.5;
            mask[(size_t)y * w + x] = fg;
            any += fg;
        }
    if (!any) {
        free(mask);
        return geo_fail(GEO_ERR_INVALID_DATA, "dimension: the image has no %s pixels", invert ? "light" : "dark");
    }
    double log_inv_s[40], log_n[40];
    uint32_t scales = 0;
    for (uint32_t s = side / 4; s >= 2 && scales < 40; s /= 2) {
        uint64_t boxes = 0;
        for (uint32_t by = 0; by < h; by += s)
            for (uint32_t bx = 0; bx < w; bx += s) {
                bool hit = false;
                for (uint32_t y = by; y < by + s && y < h && !hit; y++)
                    for (uint32_t x = bx; x < bx + s && x < w; x++)
                        if (mask[(size_t)y * w + x]) {
                            hit = true;
                            break;
                        }
                boxes += hit;
            }
        log_inv_s[scales] = log(1.0 / s);
        log_n[scales] = log((double)boxes);
        if (scales == 0)
            out->largest_box = s;
        out->smallest_box = s;
        scales++;
    }
    free(mask);
    return fit_dimension(log_inv_s, log_n, scales, out);
}

/* ---- SVG polylines ------------------------------------------------------------------ */

geo_status geo_polylines_write_svg(const char *path, const geo_mesh *m)
{
    if (m->line_count == 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: no polylines to write", path);
    float minx = INFINITY, miny = INFINITY, maxx = -INFINITY, maxy = -INFINITY;
    for (uint32_t i = 0; i < m->line_offsets[m->line_count]; i++) {
        const float *p = m->positions + 3 * (size_t)m->line_indices[i];
        minx = fminf(minx, p[0]);
        maxx = fmaxf(maxx, p[0]);
        miny = fminf(miny, p[1]);
        maxy = fmaxf(maxy, p[1]);
    }
    float w = maxx - minx, h = maxy - miny, pad = 0.02f * fmaxf(w, h) + 1e-6f;
    geo_output out;
    geo_status s = geo_output_open(&out, path, m->allocator);
    if (s)
        return s;
    fprintf(out.file,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
            "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"%.9g %.9g %.9g %.9g\" width=\"800\" height=\"%.0f\">\n",
            (double)(minx - pad), (double)(-maxy - pad), (double)(w + 2 * pad), (double)(h + 2 * pad),
            800.0 * (h + 2 * pad) / (w + 2 * pad));
    for (uint32_t l = 0; l < m->line_count; l++) {
        fprintf(out.file, "<polyline fill=\"none\" stroke=\"black\" stroke-width=\"%.6g\" points=\"",
                (double)(fmaxf(w, h) / 800.0f));
        for (uint32_t i = m->line_offsets[l]; i < m->line_offsets[l + 1]; i++) {
            const float *p = m->positions + 3 * (size_t)m->line_indices[i];
            fprintf(out.file, "%s%.9g,%.9g", i == m->line_offsets[l] ? "" : " ", (double)p[0], (double)-p[1]);
        }
        fprintf(out.file, "\"/>\n");
    }
    fprintf(out.file, "</svg>\n");
    return geo_output_commit(&out);
}

geo_status geo_polylines_read_svg(const char *path, geo_mesh **out)
{
    *out = NULL;
    FILE *in = fopen(path, "rb");
    if (!in)
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    fseek(in, 0, SEEK_END);
    long size = ftell(in);
    fseek(in, 0, SEEK_SET);
    if (size < 0 || size > (1l << 30)) {
        fclose(in);
        return geo_fail(GEO_ERR_LIMIT, "%s: file too large", path);
    }
    char *text = malloc((size_t)size + 1);
    if (!text || fread(text, 1, (size_t)size, in) != (size_t)size) {
        free(text);
        fclose(in);
        return text ? geo_fail(GEO_ERR_IO, "%s: read failed", path) : geo_fail_oom();
    }
    fclose(in);
    text[size] = '\0';
    geo_mesh *m;
    geo_status s = geo_mesh_create(NULL, &m);
    uint32_t *idx = NULL;
    size_t idx_cap = 0;
    for (char *p = text; !s && (p = strstr(p, "points=\"")) != NULL;) {
        p += 8;
        size_t n = 0;
        while (*p && *p != '"') {
            char *end;
            errno = 0;
            double x = strtod(p, &end);
            if (end == p)
                break;
            p = end;
            while (*p == ',' || isspace((unsigned char)*p))
                p++;
            double y = strtod(p, &end);
            if (end == p || errno || !isfinite(x) || !isfinite(y)) {
                s = geo_fail(GEO_ERR_INVALID_DATA, "%s: malformed points attribute", path);
                break;
            }
            p = end;
            while (*p == ',' || isspace((unsigned char)*p))
                p++;
            uint32_t v;
            s = geo_mesh_add_vertex(m, (float)x, (float)-y, 0.0f, &v);
            if (s)
                break;
            if (!geo_grow(NULL, (void **)&idx, &idx_cap, n + 1, sizeof *idx, 1024)) {
                s = geo_fail_oom();
                break;
            }
            idx[n++] = v;
        }
        if (!s && n >= 2)
            s = geo_mesh_add_line(m, idx, (uint32_t)n);
    }
    free(idx);
    free(text);
    if (!s && m->line_count == 0)
        s = geo_fail(GEO_ERR_INVALID_DATA, "%s: no <polyline points=\"...\"> found", path);
    if (s) {
        geo_mesh_destroy(m);
        return s;
    }
    *out = m;
    return GEO_OK;
}
