/* Bicubic Bézier patches and curved PN triangles (book §8.12–8.15). */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE /* madvise */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#if defined(__GNUC__)
#include <immintrin.h>
#endif
#endif
#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "geo/patch.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/format_io.h"
#include "internal/float_text.h"
#include "internal/output.h"

#define DEFAULT_MAX_VERTICES (1ull << 28)

static double cpu_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

/* ---- patch sets --------------------------------------------------------------- */

geo_status geo_patch_set_create(const geo_allocator *allocator, uint32_t patch_count, geo_patch_set **out)
{
    *out = NULL;
    if (patch_count > (1u << 24))
        return geo_fail(GEO_ERR_LIMIT, "patch set: %u patches (limit 2^24)", patch_count);
    geo_patch_set *s = geo_alloc(allocator, sizeof *s);
    if (!s)
        return geo_fail_oom();
    s->patch_count = patch_count;
    s->allocator = allocator;
    size_t bytes = (size_t)patch_count * 48 * sizeof(double);
    s->control = geo_alloc(allocator, bytes);
    if (!s->control) {
        geo_free(allocator, s, sizeof *s);
        return geo_fail_oom();
    }
    memset(s->control, 0, bytes);
    *out = s;
    return GEO_OK;
}

void geo_patch_set_destroy(geo_patch_set *s)
{
    if (!s)
        return;
    geo_free(s->allocator, s->control, (size_t)s->patch_count * 48 * sizeof(double));
    geo_free(s->allocator, s, sizeof *s);
}

/* ---- reading -------------------------------------------------------------------- */

typedef struct line_reader {
    const char *p, *end, *name;
    const char *line, *eol; /* current line */
    uint32_t number;
} line_reader;

/* Advances to the next non-blank line; false at the end of the data. */
static bool next_line(line_reader *r)
{
    while (r->p < r->end) {
        const char *eol = memchr(r->p, '\n', (size_t)(r->end - r->p));
        if (!eol)
            eol = r->end;
        r->line = r->p;
        r->eol = eol;
        r->number++;
        r->p = eol < r->end ? eol + 1 : r->end;
        const char *q = r->line;
        while (q < eol && (*q == ' ' || *q == '\t' || *q == '\r'))
            q++;
        if (q < eol)
            return true;
    }
    r->line = r->eol = r->end;
    return false;
}

static bool is_sep(char c) { return c == ' ' || c == '\t' || c == '\r' || c == ','; }

/* Parses exactly `n` numbers (doubles) from the current line, separated by
 * blanks or commas; `what` names the line's role in messages. */
static geo_status parse_numbers(const line_reader *r, double *out, int n, const char *what)
{
    const char *q = r->line;
    for (int k = 0; k < n; k++) {
        while (q < r->eol && is_sep(*q))
            q++;
        const char *next;
        if (q == r->eol)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: %s: expected %d numbers, found %d", r->name, r->number,
                            what, n, k);
        if (!geo_parse_double(q, r->eol, &out[k], &next) || (next < r->eol && !is_sep(*next)))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: %s: not a finite number: '%.*s'", r->name, r->number,
                            what, (int)(r->eol - q > 24 ? 24 : r->eol - q), q);
        q = next;
    }
    while (q < r->eol && is_sep(*q))
        q++;
    if (q != r->eol)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: %s: expected %d numbers, found more", r->name, r->number,
                        what, n);
    return GEO_OK;
}

/* The tessellator's outputs are float, and its float forward-difference
 * chains carry power-basis coefficients and derivatives of up to 8 times the
 * control points' magnitude: coordinates beyond FLT_MAX / 16 would give
 * infinite vertices and normals. */
#define PATCH_COORDINATE_MAX ((double)FLT_MAX / 16)

static geo_status parse_coordinates(const line_reader *r, double out[3], const char *what)
{
    geo_status s = parse_numbers(r, out, 3, what);
    for (int d = 0; d < 3 && !s; d++)
        if (!(fabs(out[d]) <= PATCH_COORDINATE_MAX))
            s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: %s: coordinate %g beyond the float range (+-%g)", r->name,
                         r->number, what, out[d], PATCH_COORDINATE_MAX);
    return s;
}

static geo_status parse_count(const line_reader *r, uint64_t limit, const char *what, uint32_t *out)
{
    double v;
    geo_status s = parse_numbers(r, &v, 1, what);
    if (s)
        return s;
    if (v != floor(v) || v < 1 || v > (double)limit)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: %s %g is not an integer in 1..%llu", r->name, r->number, what,
                        v, (unsigned long long)limit);
    *out = (uint32_t)v;
    return GEO_OK;
}

static geo_status read_bpt(line_reader *r, uint32_t n, const geo_allocator *allocator, geo_patch_set **out)
{
    geo_patch_set *set;
    geo_status s = geo_patch_set_create(allocator, n, &set);
    if (s)
        return s;
    for (uint32_t p = 0; p < n && !s; p++) {
        if (!next_line(r)) {
            s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: unexpected end of file: %u patches declared, %u found",
                         r->name, r->number, n, p);
            break;
        }
        double deg[2];
        s = parse_numbers(r, deg, 2, "patch degree line");
        if (s)
            break;
        if (deg[0] != 3 || deg[1] != 3) {
            s = geo_fail(GEO_ERR_UNSUPPORTED, "%s:%u: patch %u has degree %g x %g; only bicubic (3 3) is supported",
                         r->name, r->number, p + 1, deg[0], deg[1]);
            break;
        }
        for (int k = 0; k < 16 && !s; k++) {
            if (!next_line(r)) {
                s = geo_fail(GEO_ERR_INVALID_DATA,
                             "%s:%u: unexpected end of file in patch %u: 16 control points needed, %d found", r->name,
                             r->number, p + 1, k);
                break;
            }
            s = parse_coordinates(r, set->control + ((size_t)p * 16 + k) * 3, "control point");
        }
    }
    if (!s && next_line(r))
        s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: data after the %u declared patches", r->name, r->number, n);
    if (s) {
        geo_patch_set_destroy(set);
        return s;
    }
    *out = set;
    return GEO_OK;
}

static geo_status read_newell(line_reader *r, uint32_t n, const geo_allocator *allocator, geo_patch_set **out)
{
    uint32_t *idx = malloc((size_t)n * 16 * sizeof(uint32_t));
    uint32_t *idx_line = malloc((size_t)n * sizeof(uint32_t));
    double *verts = NULL;
    geo_patch_set *set = NULL;
    geo_status s = GEO_OK;
    if (!idx || !idx_line) {
        s = geo_fail_oom();
        goto done;
    }
    for (uint32_t p = 0; p < n && !s; p++) {
        if (p > 0 && !next_line(r)) {
            s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: unexpected end of file: %u patches declared, %u found",
                         r->name, r->number, n, p);
            break;
        }
        double v[16];
        s = parse_numbers(r, v, 16, "patch (16 control point indices)");
        for (int k = 0; k < 16 && !s; k++) {
            if (v[k] != floor(v[k]) || v[k] < 1 || v[k] > 4294967295.0)
                s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: index %g is not a positive integer (indices are 1-based)",
                             r->name, r->number, v[k]);
            else
                idx[p * 16 + k] = (uint32_t)v[k];
        }
        idx_line[p] = r->number;
    }
    uint32_t nv = 0;
    if (!s) {
        if (!next_line(r))
            s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: unexpected end of file: vertex count missing", r->name,
                         r->number);
        else
            s = parse_count(r, (uint64_t)(r->end - r->p) / 5 + 1, "vertex count", &nv);
    }
    if (!s) {
        verts = malloc((size_t)nv * 3 * sizeof(double));
        if (!verts)
            s = geo_fail_oom();
    }
    for (uint32_t i = 0; i < nv && !s; i++) {
        if (!next_line(r)) {
            s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: unexpected end of file: %u vertices declared, %u found",
                         r->name, r->number, nv, i);
            break;
        }
        s = parse_coordinates(r, verts + (size_t)i * 3, "vertex");
    }
    if (!s && next_line(r))
        s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: data after the %u declared vertices", r->name, r->number, nv);
    if (!s)
        s = geo_patch_set_create(allocator, n, &set);
    for (uint32_t p = 0; p < n && !s; p++)
        for (int k = 0; k < 16 && !s; k++) {
            uint32_t i = idx[p * 16 + k];
            if (i > nv)
                s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: index %u out of range (%u vertices)", r->name,
                             idx_line[p], i, nv);
            else
                memcpy(set->control + ((size_t)p * 16 + k) * 3, verts + (size_t)(i - 1) * 3, 3 * sizeof(double));
        }
    if (s) {
        geo_patch_set_destroy(set);
        set = NULL;
    }
done:
    free(idx);
    free(idx_line);
    free(verts);
    if (!s)
        *out = set;
    return s;
}

geo_status geo_patch_set_read_memory(const void *data, size_t size, const char *name, const geo_allocator *allocator,
                                     geo_patch_set **out)
{
    *out = NULL;
    line_reader r = {data, (const char *)data + size, name ? name : "<memory>", NULL, NULL, 0};
    if (!next_line(&r))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: empty file", r.name);
    uint32_t n;
    /* Every patch takes at least 17 lines of a few bytes (bpt) or one line of
     * 16 indices (teaset): a count beyond size / 30 cannot be honest. */
    geo_status s = parse_count(&r, size / 30 + 1, "patch count", &n);
    if (s)
        return s;
    if (!next_line(&r))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: unexpected end of file after the patch count", r.name, r.number);
    /* Told apart by the second line: "3 3" for .bpt, 16 indices for teaset. */
    bool newell = memchr(r.line, ',', (size_t)(r.eol - r.line)) != NULL;
    if (newell)
        return read_newell(&r, n, allocator, out);
    r.p = r.line; /* the bpt reader starts at the degree line */
    r.number--;
    return read_bpt(&r, n, allocator, out);
}

geo_status geo_patch_set_read(const char *path, const geo_allocator *allocator, geo_patch_set **out)
{
    *out = NULL;
    char *buf;
    size_t len;
    geo_status s = geo_read_whole_file(path, 2, &buf, &len);
    if (!s)
        s = geo_patch_set_read_memory(buf, len, path, allocator, out);
    free(buf);
    return s;
}

geo_status geo_patch_set_write_bpt(const char *path, const geo_patch_set *set)
{
    geo_output out;
    geo_status s = geo_output_open(&out, path);
    if (s)
        return s;
    fprintf(out.file, "%u\n", set->patch_count);
    char b[3][GEO_FLOAT_TEXT_MAX];
    for (uint32_t p = 0; p < set->patch_count; p++) {
        fputs("3 3\n", out.file);
        for (int k = 0; k < 16; k++) {
            const double *c = set->control + ((size_t)p * 16 + k) * 3;
            for (int d = 0; d < 3; d++)
                geo_format_float(b[d], (float)c[d]);
            fprintf(out.file, "%s %s %s\n", b[0], b[1], b[2]);
        }
    }
    return geo_output_commit(&out);
}

geo_status geo_patch_set_example(const geo_allocator *allocator, geo_patch_set **out)
{
    /* A 7x7 net of heights over [0,3]^2: four patches sharing edges, with the
     * three points around every interior join collinear (C1, §8.12). */
    static const double z[7][7] = {{0, 0.4, 0.8, 0.6, 0.4, 0.2, 0},     {0.3, 0.9, 1.2, 1.0, 0.8, 0.5, 0.2},
                                   {0.5, 1.2, 1.8, 1.5, 1.2, 0.8, 0.4}, {0.4, 1.0, 1.4, 1.1, 0.8, 0.5, 0.3},
                                   {0.3, 0.8, 1.0, 0.7, 0.4, 0.2, 0.2}, {0.1, 0.4, 0.5, 0.3, 0.0, -0.2, 0},
                                   {0, 0.1, 0.2, 0.1, -0.3, -0.5, -0.2}};
    geo_status s = geo_patch_set_create(allocator, 4, out);
    if (s)
        return s;
    for (uint32_t p = 0; p < 4; p++) {
        uint32_t pi = p / 2, pj = p % 2;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double *c = (*out)->control + ((size_t)p * 16 + i * 4 + j) * 3;
                int gi = (int)pi * 3 + i, gj = (int)pj * 3 + j;
                double h = z[gi][gj];
                /* Enforce the C1 condition at the interior joins by averaging. */
                if (gi == 3)
                    h = 0.5 * (z[2][gj] + z[4][gj]);
                if (gj == 3)
                    h = 0.5 * ((gi == 3 ? 0.5 * (z[2][2] + z[4][2]) : z[gi][2]) +
                               (gi == 3 ? 0.5 * (z[2][4] + z[4][4]) : z[gi][4]));
                c[0] = 0.5 * gi;
                c[1] = 0.5 * gj;
                c[2] = h;
            }
    }
    return GEO_OK;
}

/* ---- evaluation ------------------------------------------------------------------- */

static void bernstein3(double t, double w[4], double dw[4])
{
    double s = 1.0 - t;
    w[0] = s * s * s;
    w[1] = 3 * t * s * s;
    w[2] = 3 * t * t * s;
    w[3] = t * t * t;
    if (dw) {
        dw[0] = -3 * s * s;
        dw[1] = 3 * s * s - 6 * t * s;
        dw[2] = 6 * t * s - 3 * t * t;
        dw[3] = 3 * t * t;
    }
}

/* Position and the two partial derivatives by the double Bernstein sum (§8.12). */
static void patch_eval_direct(const double *cp, double u, double v, double p[3], double du[3], double dv[3])
{
    double wu[4], wv[4], dwu[4], dwv[4];
    bernstein3(u, wu, dwu);
    bernstein3(v, wv, dwv);
    for (int d = 0; d < 3; d++) {
        double sp = 0, su = 0, sv = 0;
        for (int i = 0; i < 4; i++)
            for (int j = 0; j < 4; j++) {
                double c = cp[(i * 4 + j) * 3 + d];
                sp += wu[i] * wv[j] * c;
                su += dwu[i] * wv[j] * c;
                sv += wu[i] * dwv[j] * c;
            }
        p[d] = sp;
        if (du)
            du[d] = su;
        if (dv)
            dv[d] = sv;
    }
}

static double patch_scale2(const double *cp)
{
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int k = 0; k < 16; k++)
        for (int d = 0; d < 3; d++) {
            lo[d] = fmin(lo[d], cp[k * 3 + d]);
            hi[d] = fmax(hi[d], cp[k * 3 + d]);
        }
    double e = 0;
    for (int d = 0; d < 3; d++)
        e += (hi[d] - lo[d]) * (hi[d] - lo[d]);
    return e;
}

/* Unit normal from the partial derivatives; where they are parallel or
 * vanish (a collapsed edge), the normal a short way inside the patch. */
static bool patch_normal(const double *cp, double u, double v, const double du[3], const double dv[3],
                         double scale2, double n[3])
{
    double x = du[1] * dv[2] - du[2] * dv[1], y = du[2] * dv[0] - du[0] * dv[2], z = du[0] * dv[1] - du[1] * dv[0];
    double len2 = x * x + y * y + z * z;
    bool degenerate = !(len2 > 1e-20 * scale2 * scale2);
    if (degenerate) {
        double p[3], a[3], b[3];
        double uu = u < 0.5 ? u + 1e-3 : u - 1e-3, vv = v < 0.5 ? v + 1e-3 : v - 1e-3;
        patch_eval_direct(cp, uu, vv, p, a, b);
        x = a[1] * b[2] - a[2] * b[1];
        y = a[2] * b[0] - a[0] * b[2];
        z = a[0] * b[1] - a[1] * b[0];
        len2 = x * x + y * y + z * z;
    }
    double inv = len2 > 0 ? 1.0 / sqrt(len2) : 0.0;
    n[0] = x * inv;
    n[1] = y * inv;
    n[2] = z * inv;
    return degenerate;
}

void geo_patch_evaluate(const geo_patch_set *set, uint32_t patch, double u, double v, double position[3],
                        double normal[3])
{
    const double *cp = set->control + (size_t)patch * 48;
    double du[3], dv[3];
    patch_eval_direct(cp, u, v, position, du, dv);
    if (normal)
        patch_normal(cp, u, v, du, dv, patch_scale2(cp), normal);
}

/* ---- exact vertex welding ------------------------------------------------------------ */

/* Open-addressing table from a position's bit pattern to a vertex index.
 * Only exactly equal positions merge: shared edges are made bit-identical
 * beforehand, so no epsilon (and none of its false merges) is needed. */
typedef struct welder {
    uint32_t *slots; /* vertex index + 1, 0 = empty */
    uint64_t mask;
} welder;

static geo_status welder_init(welder *w, uint64_t expected)
{
    uint64_t cap = 64;
    while (cap < expected * 2)
        cap *= 2;
    w->slots = calloc(cap, sizeof(uint32_t));
    w->mask = cap - 1;
    return w->slots ? GEO_OK : geo_fail_oom();
}

static uint64_t hash_bits(const float p[3])
{
    uint32_t b[3];
    memcpy(b, p, sizeof b);
    uint64_t h = ((uint64_t)b[0] * 0x9e3779b97f4a7c15ull) ^ ((uint64_t)b[1] * 0xc2b2ae3d27d4eb4full) ^
                 ((uint64_t)b[2] * 0x165667b19e3779f9ull);
    return h ^ (h >> 29);
}

/* The slot for p: an existing vertex at exactly p among `positions`, or the empty slot to claim. */
static uint32_t *weld_slot(welder *w, const float *positions, const float p[3])
{
    uint64_t h = hash_bits(p) & w->mask;
    for (;;) {
        uint32_t *slot = &w->slots[h];
        if (*slot == 0 || memcmp(positions + (size_t)(*slot - 1) * 3, p, 3 * sizeof(float)) == 0)
            return slot;
        h = (h + 1) & w->mask;
    }
}

static void canonical_zero(float *p)
{
    for (int d = 0; d < 3; d++)
        if (p[d] == 0.0f)
            p[d] = 0.0f; /* -0 and +0 must weld */
}

/* Welding by topology (the patch tessellator's). Which grid points of
 * different patches are one vertex is decided from the control points
 * before anything is evaluated. The grid's border points are
 * computed from float copies of their own edge's control points, by an
 * expression that gives the same bits whichever way a side runs along the
 * edge; so two patch edges with equal float control points (up to reversal)
 * carry bit-identical points, and corners with equal float control points
 * are one point. Only those border points are welded, by that topology;
 * interior grid points are unique by construction and need no lookup.
 * Knowing the classes up front also gives the exact vertex count, so the
 * mesh is allocated once at its final size. */

#define NO_VERTEX UINT32_MAX
enum { EDGE_REVERSED = 1, EDGE_DEGENERATE = 2 };

/* The float copy of a control point the grid kernels start from; + 0.0f
 * turns -0 into +0, so the two zeros weld. */
static void control_point_f(const double *cp, float out[3])
{
    for (int d = 0; d < 3; d++)
        out[d] = (float)cp[d] + 0.0f;
}

/* ---- tessellation ------------------------------------------------------------------- */

geo_tessellate_options geo_tessellate_options_default(void)
{
    geo_tessellate_options o;
    memset(&o, 0, sizeof o);
    return o;
}

uint64_t geo_patch_set_estimate(const geo_patch_set *set, uint32_t level)
{
    return (uint64_t)set->patch_count * ((uint64_t)level + 1) * ((uint64_t)level + 1);
}

/* Control points of edge e of a patch in the patch's own direction:
 * e = 0: v = 0 (i = 0..3, j = 0) along u;  1: v = 1 along u;
 *     2: u = 0 (j = 0..3) along v;         3: u = 1 along v. */
static void patch_edge(const double *cp, int e, float out[12])
{
    for (int k = 0; k < 4; k++) {
        int i = e == 0 || e == 1 ? k : (e == 2 ? 0 : 3);
        int j = e == 2 || e == 3 ? k : (e == 0 ? 0 : 3);
        control_point_f(cp + (i * 4 + j) * 3, out + k * 3);
    }
}

/* Lexicographic comparison of the point sequence with its reverse: the
 * smaller one is the edge's canonical orientation, the same from both sides. */
static bool edge_reversed(const float e[12])
{
    for (int k = 0; k < 4; k++)
        for (int d = 0; d < 3; d++) {
            float a = e[k * 3 + d], b = e[(3 - k) * 3 + d];
            if (a != b)
                return b < a;
        }
    return false;
}

/* All four control points equal: the edge collapses to its corner (teapot lid and bottom). */
static bool edge_degenerate(const float e[12])
{
    for (int k = 1; k < 4; k++)
        if (memcmp(e, e + k * 3, 3 * sizeof(float)) != 0)
            return false;
    return true;
}

/* Union-find over patch directions (node 2p: u steps, 2p+1: v steps). */
static uint32_t uf_find(uint32_t *parent, uint32_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

/* A patch edge (slot 4p + e) or corner (slot 4p + c) by its float control
 * points in canonical orientation; for edges also the steps along it, so
 * edges tessellated differently never share a class. */
typedef struct edge_key {
    float c[12];
    uint32_t steps;
    uint32_t slot;
} edge_key;

static int edge_key_cmp(const void *a, const void *b)
{
    const edge_key *x = a, *y = b;
    for (int k = 0; k < 12; k++)
        if (x->c[k] != y->c[k])
            return x->c[k] < y->c[k] ? -1 : 1;
    if (x->steps != y->steps)
        return x->steps < y->steps ? -1 : 1;
    /* slots break ties, so the order (and each class's first slot) is the same on every run */
    return x->slot < y->slot ? -1 : x->slot > y->slot;
}

static bool edge_key_same(const edge_key *x, const edge_key *y)
{
    return x->steps == y->steps && memcmp(x->c, y->c, sizeof x->c) == 0;
}

/* Sorts the keys and sets class[slot] to the smallest slot of its class. */
static void classify_keys(edge_key *keys, uint32_t n, uint32_t *class_of)
{
    qsort(keys, n, sizeof *keys, edge_key_cmp);
    for (uint32_t i = 0, first = 0; i < n; i++) {
        if (i > 0 && !edge_key_same(&keys[i - 1], &keys[i]))
            first = i;
        class_of[keys[i].slot] = keys[first].slot;
    }
}

/* Edge classes of all patches: class_of[4p + e] and flags[4p + e]
 * (EDGE_REVERSED, EDGE_DEGENERATE; degenerate edges get no class).
 * steps: per patch (nu, nv), or NULL to ignore step counts. */
static geo_status classify_edges(const geo_patch_set *set, const uint32_t *steps, uint32_t *class_of, uint8_t *flags)
{
    edge_key *keys = malloc((size_t)set->patch_count * 4 * sizeof *keys);
    if (!keys)
        return geo_fail_oom();
    uint32_t nk = 0;
    for (uint32_t p = 0; p < set->patch_count; p++)
        for (int e = 0; e < 4; e++) {
            uint32_t slot = 4 * p + (uint32_t)e;
            float c[12];
            patch_edge(set->control + (size_t)p * 48, e, c);
            class_of[slot] = slot;
            flags[slot] = 0;
            if (edge_degenerate(c)) {
                flags[slot] = EDGE_DEGENERATE;
                continue;
            }
            edge_key *k = &keys[nk++];
            bool rev = edge_reversed(c);
            for (int q = 0; q < 4; q++)
                memcpy(k->c + q * 3, c + (rev ? 3 - q : q) * 3, 3 * sizeof(float));
            k->steps = steps ? steps[2 * p + (e < 2 ? 0 : 1)] : 0;
            k->slot = slot;
            flags[slot] = rev ? EDGE_REVERSED : 0;
        }
    classify_keys(keys, nk, class_of);
    free(keys);
    return GEO_OK;
}

/* Which vertex each patch's corners and border edges use: border vertices
 * are numbered 0..border_vertices-1 in the order patches first reach them,
 * then each patch's (nu-1) x (nv-1) interior block in patch order. */
typedef struct edge_welder {
    uint32_t border_vertices, vertex_count;
    uint32_t *corner;         /* 4 per patch: grid corners (0,0), (nu,0), (0,nv), (nu,nv) */
    uint32_t *edge_first;     /* 4 per patch: the vertex of the edge's canonical point 1; NO_VERTEX if collapsed */
    uint8_t *edge_flags;      /* 4 per patch */
    uint32_t *interior_first; /* per patch */
} edge_welder;

static void edge_welder_free(edge_welder *w)
{
    free(w->corner);
    free(w->edge_first);
    free(w->edge_flags);
    free(w->interior_first);
    memset(w, 0, sizeof *w);
}

static geo_status edge_welder_init(edge_welder *w, const geo_patch_set *set, const uint32_t *steps)
{
    static const int corner_cp[4] = {0, 12, 3, 15}; /* P_00, P_30, P_03, P_33 */
    uint32_t slots = set->patch_count * 4;
    memset(w, 0, sizeof *w);
    w->corner = malloc((size_t)slots * sizeof(uint32_t));
    w->edge_first = malloc((size_t)slots * sizeof(uint32_t));
    w->edge_flags = malloc(slots);
    w->interior_first = malloc((size_t)set->patch_count * sizeof(uint32_t));
    uint32_t *edge_class = malloc((size_t)slots * sizeof(uint32_t));
    uint32_t *corner_class = malloc((size_t)slots * sizeof(uint32_t));
    edge_key *keys = malloc((size_t)slots * sizeof *keys);
    geo_status s = GEO_OK;
    if (!w->corner || !w->edge_first || !w->edge_flags || !w->interior_first || !edge_class || !corner_class || !keys)
        s = geo_fail_oom();
    if (!s)
        s = classify_edges(set, steps, edge_class, w->edge_flags);
    if (!s) {
        for (uint32_t p = 0; p < set->patch_count; p++)
            for (uint32_t c = 0; c < 4; c++) {
                edge_key *k = &keys[4 * p + c];
                memset(k, 0, sizeof *k);
                control_point_f(set->control + (size_t)p * 48 + corner_cp[c] * 3, k->c);
                k->slot = 4 * p + c;
            }
        classify_keys(keys, slots, corner_class);
        /* A class's first slot is its smallest, so it is numbered when its
         * first patch is reached; these arrays then hold the class's vertex. */
        /* every vertex stands for at least one grid point, so the count stays within the checked total */
        uint32_t next = 0;
        for (uint32_t p = 0; p < set->patch_count; p++) {
            for (uint32_t c = 0; c < 4; c++) {
                uint32_t slot = 4 * p + c, first = corner_class[slot];
                w->corner[slot] = first == slot ? next++ : w->corner[first];
            }
            for (uint32_t e = 0; e < 4; e++) {
                uint32_t slot = 4 * p + e, first = edge_class[slot], n = steps[2 * p + (e < 2 ? 0 : 1)];
                if (w->edge_flags[slot] & EDGE_DEGENERATE) {
                    w->edge_first[slot] = NO_VERTEX;
                } else if (first == slot) {
                    w->edge_first[slot] = next;
                    next += n - 1;
                } else {
                    w->edge_first[slot] = w->edge_first[first];
                }
            }
        }
        w->border_vertices = next;
        for (uint32_t p = 0; p < set->patch_count; p++) {
            w->interior_first[p] = next;
            next += (steps[2 * p] - 1) * (steps[2 * p + 1] - 1);
        }
        w->vertex_count = next;
    }
    free(edge_class);
    free(corner_class);
    free(keys);
    if (s)
        edge_welder_free(w);
    return s;
}

/* The vertices along edge e of patch p, ids[0..n] in the patch's own
 * direction (n steps), corners included; a collapsed edge is its corner. */
static void edge_welder_ids(const edge_welder *w, uint32_t p, uint32_t e, uint32_t n, uint32_t *ids)
{
    static const uint32_t ends[4][2] = {{0, 1}, {2, 3}, {0, 2}, {1, 3}};
    uint32_t slot = 4 * p + e, a = w->corner[4 * p + ends[e][0]], first = w->edge_first[slot];
    bool rev = w->edge_flags[slot] & EDGE_REVERSED;
    ids[0] = a;
    ids[n] = w->corner[4 * p + ends[e][1]];
    for (uint32_t t = 1; t < n; t++)
        ids[t] = first == NO_VERTEX ? a : first + (rev ? n - t : t) - 1;
}

/* Steps per direction from a flatness tolerance: the piecewise-linear
 * interpolant on an m x n grid of a bicubic deviates by at most
 * (1/8)(Duu/m^2 + 2 Duv/(m n) + Dvv/n^2), with Duu = 6 max|Δ²_u P|,
 * Dvv = 6 max|Δ²_v P|, Duv = 9 max|Δ_u Δ_v P| (Filip, Magedson, Markot 1986). */
static void flatness_steps(const double *cp, double tol, uint32_t cap, uint32_t *nu, uint32_t *nv)
{
    double duu = 0, dvv = 0, duv = 0;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            const double *p = cp + (i * 4 + j) * 3;
            double a = 0, b = 0, c = 0;
            for (int d = 0; d < 3; d++) {
                if (i < 2) {
                    double t = p[d] - 2 * p[12 + d] + p[24 + d];
                    a += t * t;
                }
                if (j < 2) {
                    double t = p[d] - 2 * p[3 + d] + p[6 + d];
                    b += t * t;
                }
                if (i < 3 && j < 3) {
                    double t = p[d] - p[12 + d] - p[3 + d] + p[15 + d];
                    c += t * t;
                }
            }
            duu = fmax(duu, sqrt(a));
            dvv = fmax(dvv, sqrt(b));
            duv = fmax(duv, sqrt(c));
        }
    duu *= 6;
    dvv *= 6;
    duv *= 9;
    /* Each term gets a third of the budget. */
    double m = ceil(sqrt(duu * 3.0 / (8.0 * tol))), n = ceil(sqrt(dvv * 3.0 / (8.0 * tol)));
    m = fmax(m, 1);
    n = fmax(n, 1);
    while (2 * duv / (m * n) * 3.0 / 8.0 > tol && (m < cap || n < cap)) {
        if (m <= n && m < cap)
            m++;
        else if (n < cap)
            n++;
        else
            m++;
    }
    *nu = m > cap ? cap : (uint32_t)m;
    *nv = n > cap ? cap : (uint32_t)n;
}

/* Step counts per patch direction; directions joined by a shared edge (the
 * same edge classes the edge_welder uses) take their class's largest demand, so
 * every member meets the tolerance and shared edges get equal counts. */
static geo_status plan_adaptive(const geo_patch_set *set, double tol, uint32_t cap, uint32_t *steps)
{
    uint32_t nodes = set->patch_count * 2, slots = set->patch_count * 4;
    uint32_t *parent = malloc((size_t)nodes * sizeof(uint32_t));
    uint32_t *best = calloc(nodes, sizeof(uint32_t));
    uint32_t *class_of = malloc((size_t)slots * sizeof(uint32_t));
    uint8_t *flags = malloc(slots);
    geo_status s = parent && best && class_of && flags ? GEO_OK : geo_fail_oom();
    if (!s)
        s = classify_edges(set, NULL, class_of, flags);
    if (!s) {
        for (uint32_t i = 0; i < nodes; i++)
            parent[i] = i;
        for (uint32_t p = 0; p < set->patch_count; p++)
            flatness_steps(set->control + (size_t)p * 48, tol, cap, &steps[2 * p], &steps[2 * p + 1]);
        for (uint32_t slot = 0; slot < slots; slot++) {
            uint32_t first = class_of[slot];
            if (flags[slot] & EDGE_DEGENERATE || first == slot)
                continue;
            uint32_t a = uf_find(parent, 2 * (first / 4) + (first % 4 < 2 ? 0 : 1));
            uint32_t b = uf_find(parent, 2 * (slot / 4) + (slot % 4 < 2 ? 0 : 1));
            if (a != b)
                parent[a] = b;
        }
        for (uint32_t i = 0; i < nodes; i++) {
            uint32_t r = uf_find(parent, i);
            best[r] = steps[i] > best[r] ? steps[i] : best[r];
        }
        for (uint32_t i = 0; i < nodes; i++)
            steps[i] = best[uf_find(parent, i)];
    }
    free(parent);
    free(best);
    free(class_of);
    free(flags);
    return s;
}

/* ---- the grid by row-wise forward differencing (§8.14) ------------------------------ */

/* Rows between restarts from the exact polynomial. Within a block each
 * column accumulates in float only its offset from the block's first row,
 * which grows to about rows/n of the patch's size, so the rounding stays a
 * few ulps of that offset per row: blocks of n/16 rows (64 to 256) keep the
 * drift near 4 float ulps of the extent at any n while long blocks amortise
 * the restarts. */
static uint32_t fd_rows_per_block(uint32_t n)
{
    uint32_t k = n / 16;
    return k < 64 ? 64 : k > 256 ? 256 : k;
}

/* Cubic Bernstein weights at t/n in float, computed from t and n - t alike,
 * so that the weights at n - t are exactly those at t in reverse order. */
static void bernstein_weights_f(uint32_t t, uint32_t n, float w[4])
{
    float inv = 1.0f / (float)n, u = (float)t * inv, s = (float)(n - t) * inv;
    float uu = u * u, ss = s * s;
    w[0] = ss * s;
    w[1] = 3.0f * (u * ss);
    w[2] = 3.0f * (s * uu);
    w[3] = uu * u;
}

/* A border point's weights regrouped by the curve's symmetry: halved sums
 * and differences of the outer (w0, w3) and inner (w1, w2) pairs. At n - t
 * the sums are the same and the differences change sign, exactly, since
 * the weights there are those at t reversed. */
static void border_weights(const float w[4], float b[4])
{
    b[0] = 0.5f * (w[0] + w[3]);
    b[1] = 0.5f * (w[1] + w[2]);
    b[2] = 0.5f * (w[0] - w[3]);
    b[3] = 0.5f * (w[1] - w[2]);
}

/* The weights at t/n for t = 0..n, computed once per grid call and shared
 * by all its patches, each also splatted (w_a in all four lanes: the
 * kernels multiply by it from memory and keep their registers for the
 * state), and the border weights splatted likewise; past the table's size
 * (where rows are long and the weights' cost vanishes beside them) they are
 * computed per use. */
#define FD_WEIGHT_TABLE 257
typedef struct weight_table {
    uint32_t n;
    bool filled;
    float w[FD_WEIGHT_TABLE][4];
    _Alignas(16) float splat[FD_WEIGHT_TABLE][16];
    _Alignas(16) float border[FD_WEIGHT_TABLE][16];
} weight_table;

static void weight_table_init(weight_table *t, uint32_t n)
{
    t->n = n;
    t->filled = n < FD_WEIGHT_TABLE;
    if (t->filled)
        for (uint32_t i = 0; i <= n; i++) {
            float b[4];
            bernstein_weights_f(i, n, t->w[i]);
            border_weights(t->w[i], b);
            for (int a = 0; a < 16; a++) {
                t->splat[i][a] = t->w[i][a / 4];
                t->border[i][a] = b[a / 4];
            }
        }
}

static const float *weights_at(const weight_table *t, uint32_t i, float scratch[4])
{
    if (t->filled)
        return t->w[i];
    bernstein_weights_f(i, t->n, scratch);
    return scratch;
}

#if defined(__SSE2__)
/* The splatted weights at i (scratch holds 16 floats, 16-byte aligned). */
static const float *splat_at(const weight_table *t, uint32_t i, float *scratch)
{
    if (t->filled)
        return t->splat[i];
    float w[4];
    bernstein_weights_f(i, t->n, w);
    for (int a = 0; a < 16; a++)
        scratch[a] = w[a / 4];
    return scratch;
}

/* The splatted border weights at i (scratch as for splat_at). */
static const float *border_splat_at(const weight_table *t, uint32_t i, float *scratch)
{
    if (t->filled)
        return t->border[i];
    float w[4], b[4];
    bernstein_weights_f(i, t->n, w);
    border_weights(w, b);
    for (int a = 0; a < 16; a++)
        scratch[a] = b[a / 4];
    return scratch;
}
#endif

/* Both directions' tables of one grid call: nu x nv steps. */
typedef struct fd_plan {
    weight_table wu, wv_own;
    const weight_table *wv;
    bool avx; /* grid_small's kernel can run */
} fd_plan;

static void fd_plan_init(fd_plan *plan, uint32_t nu, uint32_t nv)
{
#if defined(__SSE2__) && defined(__GNUC__)
    plan->avx = __builtin_cpu_supports("avx");
#else
    plan->avx = false;
#endif
    weight_table_init(&plan->wu, nu);
    plan->wv = &plan->wu;
    if (nv != nu) {
        weight_table_init(&plan->wv_own, nv);
        plan->wv = &plan->wv_own;
    }
}

/* The patch as sum_a B_a(u) Q_a(v) with the four control curves
 * Q_a(v) = sum_b B_b(v) P_ab in power form, side by side:
 * c[p][a * 3 + xyz] is the coefficient of v^p of Q_a. */
static void patch_control_curves(const double *cp, double c[4][12])
{
    double p[4][12];
    for (int a = 0; a < 4; a++)
        for (int b = 0; b < 4; b++)
            memcpy(&p[b][a * 3], cp + (a * 4 + b) * 3, 3 * sizeof(double));
    for (int l = 0; l < 12; l++) {
        c[0][l] = p[0][l];
        c[1][l] = 3 * (p[1][l] - p[0][l]);
        c[2][l] = 3 * (p[2][l] - 2 * p[1][l] + p[0][l]);
        c[3][l] = p[3][l] - 3 * (p[2][l] - p[1][l]) - p[0][l];
    }
}

/* The state of a block: per control curve a, its value and differences
 * Δ, Δ², Δ³ in v (xyz each) as 12 floats st[a][m * 3 + xyz], padded. */
typedef float fd_state[4][16];

/* The state at v with step h from the control curves, rounded to float. */
static void curve_states(const double c[4][12], double v, double h, fd_state st)
{
    double f[12], d1[12], d2[12], d3[12];
    for (int l = 0; l < 12; l++) {
        double c1 = c[1][l], c2 = c[2][l], c3 = c[3][l];
        f[l] = ((c3 * v + c2) * v + c1) * v + c[0][l];
        /* Taylor terms f' h, f''/2 h^2, f'''/6 h^3 */
        double g1 = ((3 * c3 * v + 2 * c2) * v + c1) * h;
        double g2 = (3 * c3 * v + c2) * h * h;
        double g3 = c3 * h * h * h;
        d1[l] = g1 + g2 + g3;
        d2[l] = 2 * g2 + 6 * g3;
        d3[l] = 6 * g3;
    }
    for (int a = 0; a < 4; a++)
        for (int d = 0; d < 3; d++) {
            st[a][d] = (float)f[a * 3 + d];
            st[a][3 + d] = (float)d1[a * 3 + d];
            st[a][6 + d] = (float)d2[a * 3 + d];
            st[a][9 + d] = (float)d3[a * 3 + d];
        }
}

/* Rows `row[m]` (m < count) of the grid: column i is the Bernstein sum in u
 * of the four control curves' values st[a][m], plus `anchor` (xyz) in row
 * 0. For the state of a block (count 4) that is its first row and, in the
 * next three rows' storage, the row differences Δ, Δ², Δ³ of every column.
 * A first row given as offsets from its edge's anchor stays within rounding
 * of that edge; grid_exact_edges then writes the edge's own bits over it. */
static void state_rows(const fd_state st, const float anchor[4], const weight_table *wu, float *row0, size_t stride,
                       int count)
{
    uint32_t nu = wu->n;
#if defined(__SSE2__)
    if (count == 4) {
        /* x[a][m]: row m's xyz of control curve a, lane 3 cleared (it reads
         * the next row's x, or padding) */
        const __m128 xyz = _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1));
        __m128 x[4][4], an = _mm_loadu_ps(anchor);
        for (int a = 0; a < 4; a++)
            for (int m = 0; m < 4; m++)
                x[a][m] = _mm_and_ps(_mm_loadu_ps(st[a] + m * 3), xyz);
        for (uint32_t i = 0; i <= nu; i++) {
            _Alignas(16) float scratch[16];
            const float *w = splat_at(wu, i, scratch);
            __m128 s[4];
            for (int m = 0; m < 4; m++)
                s[m] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(_mm_load_ps(w), x[0][m]), _mm_mul_ps(_mm_load_ps(w + 12), x[3][m])),
                                  _mm_add_ps(_mm_mul_ps(_mm_load_ps(w + 4), x[1][m]), _mm_mul_ps(_mm_load_ps(w + 8), x[2][m])));
            s[0] = _mm_add_ps(an, s[0]);
            float *o = row0 + (size_t)i * 3;
            if (i < nu) {
                /* four floats where three belong: the next column overwrites the spill */
                for (int m = 0; m < 4; m++)
                    _mm_storeu_ps(o + (size_t)m * stride, s[m]);
            } else {
                for (int m = 0; m < 4; m++) {
                    _mm_storel_pi((__m64 *)(void *)(o + (size_t)m * stride), s[m]);
                    _mm_store_ss(o + (size_t)m * stride + 2, _mm_movehl_ps(s[m], s[m]));
                }
            }
        }
        return;
    }
#endif
    for (uint32_t i = 0; i <= nu; i++) {
        float scratch[4];
        const float *w = weights_at(wu, i, scratch);
        for (int m = 0; m < count; m++)
            for (int d = 0; d < 3; d++) {
                int l = m * 3 + d;
                float sum = (w[0] * st[0][l] + w[3] * st[3][l]) + (w[1] * st[1][l] + w[2] * st[2][l]);
                row0[(size_t)m * stride + (size_t)i * 3 + d] = m == 0 ? anchor[d] + sum : sum;
            }
    }
}

/* Steps a block of `rows` rows (>= 4) down the columns: rows 0..3 hold the
 * first row and the differences Δ, Δ², Δ³ (state_rows); each next row is
 * row + Δ, Δ += Δ², Δ² += Δ³, for every float of the row at once. Floats run
 * in independent lanes (each is one coordinate of one column), so any
 * grouping of them gives the same bits. The state of a group stays in
 * registers while it walks down the block: one store per four floats and
 * row. */
static void fd_block_rows(float *g, size_t stride, uint32_t rows)
{
    size_t j = 0;
#if defined(__SSE2__)
    /* the last, possibly overlapping vector reads its state before any is overwritten */
    size_t tail = stride & 3 ? stride - 4 : stride;
    __m128 tb = _mm_setzero_ps(), tp = tb, tq = tb, tr = tb;
    if (tail < stride) {
        tb = _mm_loadu_ps(g + tail);
        tp = _mm_loadu_ps(g + stride + tail);
        tq = _mm_loadu_ps(g + 2 * stride + tail);
        tr = _mm_loadu_ps(g + 3 * stride + tail);
    }
    for (; j + 12 <= stride; j += 12) {
        float *c = g + j;
        __m128 b0 = _mm_loadu_ps(c), b1 = _mm_loadu_ps(c + 4), b2 = _mm_loadu_ps(c + 8);
        __m128 p0 = _mm_loadu_ps(c + stride), p1 = _mm_loadu_ps(c + stride + 4), p2 = _mm_loadu_ps(c + stride + 8);
        __m128 q0 = _mm_loadu_ps(c + 2 * stride), q1 = _mm_loadu_ps(c + 2 * stride + 4),
               q2 = _mm_loadu_ps(c + 2 * stride + 8);
        __m128 r0 = _mm_loadu_ps(c + 3 * stride), r1 = _mm_loadu_ps(c + 3 * stride + 4),
               r2 = _mm_loadu_ps(c + 3 * stride + 8);
        __m128 f0 = _mm_setzero_ps(), f1 = f0, f2 = f0;
        for (uint32_t k = 1; k < rows; k++) {
            float *o = c + (size_t)k * stride;
            f0 = _mm_add_ps(f0, p0);
            f1 = _mm_add_ps(f1, p1);
            f2 = _mm_add_ps(f2, p2);
            p0 = _mm_add_ps(p0, q0);
            p1 = _mm_add_ps(p1, q1);
            p2 = _mm_add_ps(p2, q2);
            q0 = _mm_add_ps(q0, r0);
            q1 = _mm_add_ps(q1, r1);
            q2 = _mm_add_ps(q2, r2);
            _mm_storeu_ps(o, _mm_add_ps(b0, f0));
            _mm_storeu_ps(o + 4, _mm_add_ps(b1, f1));
            _mm_storeu_ps(o + 8, _mm_add_ps(b2, f2));
        }
    }
    for (; j + 4 <= stride; j += 4) {
        float *c = g + j;
        __m128 b = _mm_loadu_ps(c), p = _mm_loadu_ps(c + stride), q = _mm_loadu_ps(c + 2 * stride),
               r = _mm_loadu_ps(c + 3 * stride), f = _mm_setzero_ps();
        for (uint32_t k = 1; k < rows; k++) {
            f = _mm_add_ps(f, p);
            p = _mm_add_ps(p, q);
            q = _mm_add_ps(q, r);
            _mm_storeu_ps(c + (size_t)k * stride, _mm_add_ps(b, f));
        }
    }
    if (tail < stride) {
        __m128 f = _mm_setzero_ps();
        for (uint32_t k = 1; k < rows; k++) {
            f = _mm_add_ps(f, tp);
            tp = _mm_add_ps(tp, tq);
            tq = _mm_add_ps(tq, tr);
            _mm_storeu_ps(g + (size_t)k * stride + tail, _mm_add_ps(tb, f));
        }
    }
    j = stride;
#endif
    for (; j < stride; j++) {
        float b = g[j], p = g[stride + j], q = g[2 * stride + j], r = g[3 * stride + j], f = 0.0f;
        for (uint32_t k = 1; k < rows; k++) {
            f += p;
            p += q;
            q += r;
            g[(size_t)k * stride + j] = b + f;
        }
    }
}

/* The (nu+1) x (nv+1) grid of sum_a B_a(u) C_a(v) for four control curves
 * C_a, cubics in v with coefficients c[p][a * 3 + xyz]. Row k (v = k/nv)
 * is contiguous: out[(k * (nu+1) + i) * 3]. `first` (with `anchor`), when
 * given, replaces the state at v = 0; c is then needed only for later
 * blocks and short grids. The last row is left out when the caller fills
 * it (the patch's own v = 1 edge). */
static void fd_grid(const double c[4][12], const fd_state first, const float anchor[4], const weight_table *wu,
                    uint32_t nv, bool last_row, float *out)
{
    static const float no_anchor[4] = {0, 0, 0, 0};
    size_t stride = (size_t)(wu->n + 1) * 3;
    double h = 1.0 / nv;
    uint32_t per = fd_rows_per_block(nv), blocks = (nv + per - 1) / per, r0 = 0;
    fd_state st;
    for (uint32_t b = 0; b < blocks; b++) {
        uint32_t len = (nv - r0) / (blocks - b);
        float *g = out + (size_t)r0 * stride;
        for (uint32_t k = 0; k < len; k++) {
            const float *an = no_anchor;
            const float(*state)[16] = (const float(*)[16])st;
            if (r0 + k == 0 && first) {
                state = first;
                an = anchor;
            } else {
                curve_states(c, (double)(r0 + k) * h, h, st);
            }
            if (len >= 4) {
                state_rows(state, an, wu, g, stride, 4);
                fd_block_rows(g, stride, len);
                break;
            }
            state_rows(state, an, wu, g + (size_t)k * stride, stride, 1);
        }
        r0 += len;
    }
    if (last_row) {
        curve_states(c, 1.0, h, st);
        state_rows((const float(*)[16])st, no_anchor, wu, out + (size_t)nv * stride, stride, 1);
    }
}

/* A border curve ready for exact evaluation: the anchor A = (P0 + P3) / 2
 * and the control points' offsets O_a = P_a - A, in float, and from those
 * the sums O_0 + O_3, O_1 + O_2 and differences O_0 - O_3, O_1 - O_2. When
 * the curve is reversed, A, the offsets' order and the sums stay and the
 * differences change sign, exactly; a coordinate that is constant along the
 * curve (a collapsed edge, a planar border) has zero offsets, so it comes
 * out exactly. Zeros are +0 (they must weld): no offset, sum or difference
 * is -0, and so no point is. */
typedef struct border_curve {
    float anchor[4];
    float offset[4][4];
    float sum[2][4], diff[2][4];
    float end[2][4]; /* P0 and P3 themselves: corners are shared beyond the edge */
} border_curve;

/* The patch's control points in float, (x, y, z, 0) each, zeros made +0
 * (adding +0 does that and nothing else): p[a][b] = P_ab. */
static void patch_controls_f(const double *cp, float p[4][4][4])
{
    for (int k = 0; k < 16; k++) {
#if defined(__SSE2__)
        __m128 xy = _mm_cvtpd_ps(_mm_loadu_pd(cp + k * 3)), z = _mm_cvtpd_ps(_mm_load_sd(cp + k * 3 + 2));
        _mm_storeu_ps(p[k / 4][k % 4], _mm_add_ps(_mm_movelh_ps(xy, z), _mm_setzero_ps()));
#else
        for (int d = 0; d < 3; d++)
            p[k / 4][k % 4][d] = (float)cp[k * 3 + d] + 0.0f;
        p[k / 4][k % 4][3] = 0.0f;
#endif
    }
}

static void border_curves(const float p[4][4][4], border_curve e[4])
{
    /* edge 0 is v = 0 (P_a0), 1 is v = 1 (P_a3), 2 is u = 0 (P_0b), 3 is u = 1 (P_3b) */
    for (int c = 0; c < 4; c++) {
        const float *q[4];
        for (int k = 0; k < 4; k++)
            q[k] = c < 2 ? p[k][c ? 3 : 0] : p[c == 2 ? 0 : 3][k];
#if defined(__SSE2__)
        __m128 q0 = _mm_loadu_ps(q[0]), q3 = _mm_loadu_ps(q[3]);
        __m128 an = _mm_mul_ps(_mm_add_ps(q0, q3), _mm_set1_ps(0.5f));
        _mm_storeu_ps(e[c].end[0], q0);
        _mm_storeu_ps(e[c].end[1], q3);
        _mm_storeu_ps(e[c].anchor, an);
        __m128 o[4];
        for (int k = 0; k < 4; k++) {
            o[k] = _mm_sub_ps(_mm_loadu_ps(q[k]), an);
            _mm_storeu_ps(e[c].offset[k], o[k]);
        }
        _mm_storeu_ps(e[c].sum[0], _mm_add_ps(o[0], o[3]));
        _mm_storeu_ps(e[c].sum[1], _mm_add_ps(o[1], o[2]));
        _mm_storeu_ps(e[c].diff[0], _mm_sub_ps(o[0], o[3]));
        _mm_storeu_ps(e[c].diff[1], _mm_sub_ps(o[1], o[2]));
#else
        for (int d = 0; d < 4; d++) {
            e[c].end[0][d] = q[0][d];
            e[c].end[1][d] = q[3][d];
            e[c].anchor[d] = (q[0][d] + q[3][d]) * 0.5f;
            for (int k = 0; k < 4; k++)
                e[c].offset[k][d] = q[k][d] - e[c].anchor[d];
            e[c].sum[0][d] = e[c].offset[0][d] + e[c].offset[3][d];
            e[c].sum[1][d] = e[c].offset[1][d] + e[c].offset[2][d];
            e[c].diff[0][d] = e[c].offset[0][d] - e[c].offset[3][d];
            e[c].diff[1][d] = e[c].offset[1][d] - e[c].offset[2][d];
        }
#endif
    }
}

/* The block state at v = 0 in float from the control points: the control
 * curves' values as offsets from edge 0's anchor (edge 0's own offsets),
 * and their differences. */
static void first_state(const float p[4][4][4], const border_curve *edge0, uint32_t nv, fd_state st)
{
    float h = 1.0f / (float)nv;
#if defined(__SSE2__)
    __m128 h3 = _mm_set1_ps(3 * h), h3h = _mm_set1_ps(3 * h * h), hhh = _mm_set1_ps(h * h * h);
    __m128 two = _mm_set1_ps(2.0f), six = _mm_set1_ps(6.0f);
    for (int a = 0; a < 4; a++) {
        __m128 p0 = _mm_loadu_ps(p[a][0]), p1 = _mm_loadu_ps(p[a][1]), p2 = _mm_loadu_ps(p[a][2]),
               p3 = _mm_loadu_ps(p[a][3]);
        __m128 d0 = _mm_sub_ps(p1, p0), d1 = _mm_sub_ps(p2, p1), d2 = _mm_sub_ps(p3, p2);
        __m128 e1 = _mm_sub_ps(d1, d0), e2 = _mm_sub_ps(d2, d1);
        __m128 g1 = _mm_mul_ps(d0, h3), g2 = _mm_mul_ps(e1, h3h), g3 = _mm_mul_ps(_mm_sub_ps(e2, e1), hhh);
        __m128 g36 = _mm_mul_ps(six, g3);
        /* four-float stores three floats apart, in order: each overwrites the last one's spill */
        _mm_storeu_ps(st[a], _mm_loadu_ps(edge0->offset[a]));
        _mm_storeu_ps(st[a] + 3, _mm_add_ps(_mm_add_ps(g1, g2), g3));
        _mm_storeu_ps(st[a] + 6, _mm_add_ps(_mm_mul_ps(two, g2), g36));
        _mm_storeu_ps(st[a] + 9, g36);
    }
#else
    float h3 = 3 * h, h3h = 3 * h * h, hhh = h * h * h;
    for (int a = 0; a < 4; a++)
        for (int d = 0; d < 3; d++) {
            float p0 = p[a][0][d], p1 = p[a][1][d], p2 = p[a][2][d], p3 = p[a][3][d];
            float e1 = (p2 - p1) - (p1 - p0), e2 = (p3 - p2) - (p2 - p1);
            float g1 = (p1 - p0) * h3, g2 = e1 * h3h, g3 = (e2 - e1) * hhh;
            st[a][d] = edge0->offset[a][d];
            st[a][3 + d] = (g1 + g2) + g3;
            st[a][6 + d] = 2 * g2 + 6 * g3;
            st[a][9 + d] = 6 * g3;
        }
#endif
}

/* Point t/n of a border curve: the anchor plus the Bernstein sum of the
 * offsets, split into the part even under reversal (sums times sums of
 * weights) and the odd part (differences times differences):
 * w0 O0 + w3 O3 = ((w0 + w3)(O0 + O3) + (w0 - w3)(O0 - O3)) / 2, likewise
 * for 1 and 2. Reversed control points with reversed weights flip the sign
 * of both factors of each odd product, so an edge shared by two patches
 * comes out bit-identical whichever way each runs along it, and the points
 * at t and n - t share both parts (border_pair). */
#if !defined(__SSE2__)
static void border_point(const border_curve *e, const float w[4], float *o)
{
    float b[4];
    border_weights(w, b);
    for (int d = 0; d < 3; d++) {
        float even = b[0] * e->sum[0][d] + b[1] * e->sum[1][d];
        float odd = b[2] * e->diff[0][d] + b[3] * e->diff[1][d];
        o[d] = e->anchor[d] + (even + odd);
    }
}
#endif

#if defined(__SSE2__)
/* A border curve's anchor, sums and differences in registers, and its
 * point at the splatted border weights b, as border_point computes it. */
typedef struct border_regs {
    __m128 an, s0, s1, d0, d1;
} border_regs;

static border_regs border_load(const border_curve *e)
{
    border_regs r = {_mm_loadu_ps(e->anchor), _mm_loadu_ps(e->sum[0]), _mm_loadu_ps(e->sum[1]),
                     _mm_loadu_ps(e->diff[0]), _mm_loadu_ps(e->diff[1])};
    return r;
}

static __m128 border_even(const border_regs *r, const float *b)
{
    return _mm_add_ps(_mm_mul_ps(_mm_load_ps(b), r->s0), _mm_mul_ps(_mm_load_ps(b + 4), r->s1));
}

static __m128 border_odd(const border_regs *r, const float *b)
{
    return _mm_add_ps(_mm_mul_ps(_mm_load_ps(b + 8), r->d0), _mm_mul_ps(_mm_load_ps(b + 12), r->d1));
}

static __m128 border_at(const border_regs *r, const float *b)
{
    return _mm_add_ps(r->an, _mm_add_ps(border_even(r, b), border_odd(r, b)));
}

/* Points t and n - t at once from the border weights at t: the even part
 * is shared, the odd part's sign flips, and x - y is x + (-y) exactly, so
 * both are border_at's bits. */
static void border_pair(const border_regs *r, const float *b, __m128 *at_t, __m128 *at_n_t)
{
    __m128 even = border_even(r, b), odd = border_odd(r, b);
    *at_t = _mm_add_ps(r->an, _mm_add_ps(even, odd));
    *at_n_t = _mm_add_ps(r->an, _mm_sub_ps(even, odd));
}

static void store3(float *o, __m128 v)
{
    _mm_storel_pi((__m64 *)(void *)o, v);
    _mm_store_ss(o + 2, _mm_movehl_ps(v, v));
}

/* The small kernel's pieces are inlined into it with n a constant (see
 * grid_small), so that their loops unroll and the table look-ups fold. */
#if defined(__GNUC__)
#define FD_INLINE __attribute__((always_inline)) inline
#else
#define FD_INLINE inline
#endif

/* The border weights at t of a table of n steps: n < FD_WEIGHT_TABLE is
 * the table's own test for being filled, spelled so that it folds where n
 * is a constant. */
static FD_INLINE const float *border_weights_at(const weight_table *w, uint32_t n, uint32_t t, float *scratch)
{
    return n < FD_WEIGHT_TABLE ? w->border[t] : border_splat_at(w, t, scratch);
}

/* The interior points of the row edges v = 0 (e0, into row0) and v = 1
 * (e1, into row1), points t and n - t as a pair (border_pair). The left
 * one's four-float store spills onto a point written after it (the next
 * pair's, the middle one, or its own partner), the right one's and the
 * middle one's could not, so they store three. */
static void border_rows(const border_regs *e0, const border_regs *e1, const weight_table *wu, uint32_t n, float *row0,
                        float *row1)
{
    uint32_t t = 1;
    for (; 2 * t < n; t++) {
        _Alignas(16) float scratch[16];
        const float *b = border_weights_at(wu, n, t, scratch);
        __m128 l0, r0, l1, r1;
        border_pair(e0, b, &l0, &r0);
        border_pair(e1, b, &l1, &r1);
        _mm_storeu_ps(row0 + (size_t)t * 3, l0);
        store3(row0 + (size_t)(n - t) * 3, r0);
        _mm_storeu_ps(row1 + (size_t)t * 3, l1);
        store3(row1 + (size_t)(n - t) * 3, r1);
    }
    if (2 * t == n) {
        _Alignas(16) float scratch[16];
        const float *b = border_weights_at(wu, n, t, scratch);
        store3(row0 + (size_t)t * 3, border_at(e0, b));
        store3(row1 + (size_t)t * 3, border_at(e1, b));
    }
}

/* The interior points of the column edges u = 0 (e2) and u = 1 (e3) of a
 * grid of nu + 1 columns at pos, paired likewise. u = 0 stores three
 * floats (a spill would land on the interior), and so does u = 1 but for
 * the lower point of each pair, whose spill lands on the next row's u = 0
 * point, written after it (the last on a corner, written last). */
static void border_columns(const border_regs *e2, const border_regs *e3, const weight_table *wv, uint32_t n,
                           uint32_t nu, float *pos)
{
    uint32_t t = 1;
    size_t stride = ((size_t)nu + 1) * 3;
    for (; 2 * t < n; t++) {
        _Alignas(16) float scratch[16];
        const float *b = border_weights_at(wv, n, t, scratch);
        __m128 l2, r2, l3, r3;
        border_pair(e2, b, &l2, &r2);
        border_pair(e3, b, &l3, &r3);
        float *o = pos + (size_t)t * stride, *q = pos + (size_t)(n - t) * stride;
        _mm_storeu_ps(o + (size_t)nu * 3, l3);
        store3(o, l2);
        store3(q, r2);
        store3(q + (size_t)nu * 3, r3);
    }
    if (2 * t == n) {
        _Alignas(16) float scratch[16];
        const float *b = border_weights_at(wv, n, t, scratch);
        float *o = pos + (size_t)t * stride;
        store3(o, border_at(e2, b));
        store3(o + (size_t)nu * 3, border_at(e3, b));
    }
}
#endif

/* Overwrites the grid's border with each edge curve evaluated from its own
 * control points, so that neighbouring patches produce the same bits there. */
static void grid_exact_edges(const border_curve e[4], const weight_table *wu, const weight_table *wv, float *pos)
{
    uint32_t nu = wu->n, nv = wv->n;
    size_t cols = (size_t)nu + 1;
#if defined(__SSE2__)
    {
        border_regs r[4];
        for (int c = 0; c < 4; c++)
            r[c] = border_load(&e[c]);
        border_columns(&r[2], &r[3], wv, nv, nu, pos);
        border_rows(&r[0], &r[1], wu, nu, pos, pos + (size_t)nv * cols * 3);
    }
#else
    for (uint32_t k = 1; k < nv; k++) {
        float scratch[4], *o = pos + (size_t)k * cols * 3;
        const float *w = weights_at(wv, k, scratch);
        border_point(&e[2], w, o);
        border_point(&e[3], w, o + (size_t)nu * 3);
    }
    for (uint32_t i = 1; i < nu; i++) {
        float scratch[4];
        const float *w = weights_at(wu, i, scratch);
        border_point(&e[0], w, pos + (size_t)i * 3);
        border_point(&e[1], w, pos + ((size_t)nv * cols + i) * 3);
    }
#endif
    for (int r = 0; r < 2; r++) {
        float *o = pos + (r ? (size_t)nv * cols * 3 : 0);
        memcpy(o, e[2].end[r], 3 * sizeof(float));
        memcpy(o + (size_t)nu * 3, e[3].end[r], 3 * sizeof(float));
    }
}

#if defined(__SSE2__) && defined(__GNUC__)
#define FD_HAVE_AVX_KERNEL 1
/* Grids of at most this many steps each way take grid_small: at such sizes
 * the per-patch setup of the row-wise path (control curves in double, the
 * block state, its Bernstein sums per column) costs as much as the
 * differencing itself. Sixteen float steps in u and sixteen in v keep the
 * accumulated rounding under a dozen ulps of the patch's coordinates, well
 * inside the 2e-6 x extent bound. */
#define FD_SMALL 16

/* The small kernel runs with AVX where the processor has it (checked once
 * per grid call): two points per register, one in each 128-bit lane, halve
 * its arithmetic. Each lane does the same operations in the same order on
 * every processor (no fused multiply-add: the build contracts nothing), so
 * the bits are the same everywhere AVX is; without it the row-wise path
 * runs, with the same border bits (shared edges still match) and interior
 * points that may differ in their last bits. */
#define FD_AVX __attribute__((target("avx"), always_inline)) inline

/* Two points (x, y, z, 0), lo in the low lane. */
static FD_AVX __m256 lane_pair(const float *lo, const float *hi)
{
    return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_load_ps(lo)), _mm_load_ps(hi), 1);
}

static FD_AVX __m128 high_lane(__m256 v)
{
    return _mm256_extractf128_ps(v, 1);
}

/* The forward differences (§8.14) at t = 0 of the cubic Bézier with control
 * points q0..q3 and step h (h3 = 3h, h3h = 3h^2, hhh = h^3): d[0] the value,
 * d[1..3] Δ, Δ², Δ³, as first_state computes them. The power-form
 * coefficients are 3(q1 - q0), 3(q2 - 2q1 + q0) and q3 - 3q2 + 3q1 - q0, as
 * differences of differences. */
static FD_AVX void bezier_differences(__m256 q0, __m256 q1, __m256 q2, __m256 q3, float h, __m256 d[4])
{
    __m256 h3 = _mm256_set1_ps(3 * h), h3h = _mm256_set1_ps(3 * h * h), hhh = _mm256_set1_ps(h * h * h);
    __m256 d0 = _mm256_sub_ps(q1, q0), d1 = _mm256_sub_ps(q2, q1), d2 = _mm256_sub_ps(q3, q2);
    __m256 e1 = _mm256_sub_ps(d1, d0), e2 = _mm256_sub_ps(d2, d1);
    __m256 g1 = _mm256_mul_ps(d0, h3), g2 = _mm256_mul_ps(e1, h3h), g3 = _mm256_mul_ps(_mm256_sub_ps(e2, e1), hhh);
    __m256 g36 = _mm256_mul_ps(_mm256_set1_ps(6.0f), g3);
    d[0] = q0;
    d[1] = _mm256_add_ps(_mm256_add_ps(g1, g2), g3);
    d[2] = _mm256_add_ps(_mm256_add_ps(g2, g2), g36);
    d[3] = g36;
}

/* Two border curves side by side, as border_curves forms one. */
typedef struct border_pair_regs {
    __m256 an, s0, s1, d0, d1;
} border_pair_regs;

static FD_AVX border_pair_regs border_pair_from(__m256 q0, __m256 q1, __m256 q2, __m256 q3)
{
    __m256 an = _mm256_mul_ps(_mm256_add_ps(q0, q3), _mm256_set1_ps(0.5f));
    __m256 o0 = _mm256_sub_ps(q0, an), o1 = _mm256_sub_ps(q1, an), o2 = _mm256_sub_ps(q2, an),
           o3 = _mm256_sub_ps(q3, an);
    border_pair_regs r = {an, _mm256_add_ps(o0, o3), _mm256_add_ps(o1, o2), _mm256_sub_ps(o0, o3),
                          _mm256_sub_ps(o1, o2)};
    return r;
}

/* Both curves' interior points t = 1..n-1 into out[t], as border_pair
 * computes them: t and n - t from the weights at t. */
static FD_AVX void border_pair_points(const border_pair_regs *r, const weight_table *w, uint32_t n, __m256 *out)
{
    for (uint32_t t = 1; 2 * t <= n; t++) {
        _Alignas(16) float scratch[16];
        const float *b = border_weights_at(w, n, t, scratch);
        __m256 even = _mm256_add_ps(_mm256_mul_ps(_mm256_broadcast_ss(b), r->s0),
                                    _mm256_mul_ps(_mm256_broadcast_ss(b + 4), r->s1));
        __m256 odd = _mm256_add_ps(_mm256_mul_ps(_mm256_broadcast_ss(b + 8), r->d0),
                                   _mm256_mul_ps(_mm256_broadcast_ss(b + 12), r->d1));
        out[t] = _mm256_add_ps(r->an, _mm256_add_ps(even, odd));
        if (2 * t < n)
            out[n - t] = _mm256_add_ps(r->an, _mm256_sub_ps(even, odd));
    }
}

/* Steps the table one column along u: x[p] = D[1..2][p] side by side,
 * y[p] = D[3][p] in the low lane. */
static FD_AVX void table_step(__m256 x[4], __m256 y[4])
{
    for (int p = 0; p < 3; p++) {
        x[p] = _mm256_add_ps(x[p], x[p + 1]);
        y[p] = _mm256_add_ps(y[p], y[p + 1]);
    }
}

/* One patch's grid in a single pass, all state in registers: forward
 * differencing in two directions. Each control curve Q_a(v) (a along u)
 * gets its differences Δv^m at v = 0; for each m the four of them are the
 * control points of a cubic in u, whose differences Δu^p give the table
 * D[m][p] = Δu^p Δv^m P(0, 0). Stepping the table along u gives, column by
 * column, the v-differences of that column; with its value on the v = 0
 * edge, the book's loop (f += Δ; Δ += Δ²; Δ² += Δ³) then steps it down the
 * rows, two columns at a time. Only the interior is kept: the border is
 * each edge curve evaluated exactly from its own control points, as
 * grid_exact_edges evaluates it, so that neighbours share its bits.
 *
 * Stores write four floats where three belong, in an order where the spill
 * lands on a point written after it; where none is, three. */
static FD_AVX void grid_small_n(const weight_table *wu, const weight_table *wv, uint32_t nu, uint32_t nv,
                                const double *cp, float *pos)
{
    size_t stride = ((size_t)nu + 1) * 3;
    float *last = pos + (size_t)nv * stride;
    _Alignas(16) float p[4][4][4];
    {
        /* patch_controls_f four doubles at a time; the last point's read
         * would run past the patch */
        __m128 zero = _mm_setzero_ps();
        for (int k = 0; k < 15; k++) {
            __m128 v = _mm256_cvtpd_ps(_mm256_loadu_pd(cp + k * 3));
            _mm_store_ps(p[k / 4][k % 4], _mm_add_ps(_mm_blend_ps(v, zero, 8), zero));
        }
        __m128 xy = _mm_cvtpd_ps(_mm_loadu_pd(cp + 45)), z = _mm_cvtpd_ps(_mm_load_sd(cp + 47));
        _mm_store_ps(p[3][3], _mm_add_ps(_mm_movelh_ps(xy, z), zero));
    }
#define PAIR(a0, b0, a1, b1) lane_pair(p[a0][b0], p[a1][b1])

    /* edges v = 0 (P_a0) and v = 1 (P_a3), rows 0 and nv, in address
     * order: the last point's spill lands on a corner, written last */
    __m256 rows[FD_SMALL + 1];
    {
        border_pair_regs e = border_pair_from(PAIR(0, 0, 0, 3), PAIR(1, 0, 1, 3), PAIR(2, 0, 2, 3), PAIR(3, 0, 3, 3));
        border_pair_points(&e, wu, nu, rows);
        for (uint32_t t = 1; t < nu; t++) {
            _mm_storeu_ps(pos + (size_t)t * 3, _mm256_castps256_ps128(rows[t]));
            _mm_storeu_ps(last + (size_t)t * 3, high_lane(rows[t]));
        }
    }

    /* s01[m] = Δv^m of control curves 0 and 1, s23[m] of 2 and 3; then the
     * table's x (m = 1, 2) and y (m = 3) from them along u */
    float hu = 1.0f / (float)nu, hv = 1.0f / (float)nv;
    __m256 s01[4], s23[4], x[4], y[4];
    bezier_differences(PAIR(0, 0, 1, 0), PAIR(0, 1, 1, 1), PAIR(0, 2, 1, 2), PAIR(0, 3, 1, 3), hv, s01);
    bezier_differences(PAIR(2, 0, 3, 0), PAIR(2, 1, 3, 1), PAIR(2, 2, 3, 2), PAIR(2, 3, 3, 3), hv, s23);
    bezier_differences(_mm256_permute2f128_ps(s01[1], s01[2], 0x20), _mm256_permute2f128_ps(s01[1], s01[2], 0x31),
                       _mm256_permute2f128_ps(s23[1], s23[2], 0x20), _mm256_permute2f128_ps(s23[1], s23[2], 0x31), hu,
                       x);
    bezier_differences(s01[3], _mm256_permute2f128_ps(s01[3], s01[3], 0x01), s23[3],
                       _mm256_permute2f128_ps(s23[3], s23[3], 0x01), hu, y);
#undef PAIR

    /* the interior, columns i and i + 1 together (the last alone, in both
     * lanes, where their count is odd): each store's spill lands on the
     * next column, or on u = 1, written after */
    for (uint32_t i = 1; i < nu; i += 2) {
        bool pair = i + 1 < nu;
        table_step(x, y);
        __m256 x0 = x[0], y0 = y[0];
        if (pair)
            table_step(x, y);
        __m256 f = _mm256_permute2f128_ps(rows[i], rows[pair ? i + 1 : i], 0x20);
        __m256 d1 = _mm256_permute2f128_ps(x0, x[0], 0x20), d2 = _mm256_permute2f128_ps(x0, x[0], 0x31),
               d3 = _mm256_permute2f128_ps(y0, y[0], 0x20);
        float *o = pos + (size_t)i * 3;
        for (uint32_t k = 1; k < nv; k++) {
            o += stride;
            f = _mm256_add_ps(f, d1);
            d1 = _mm256_add_ps(d1, d2);
            d2 = _mm256_add_ps(d2, d3);
            _mm_storeu_ps(o, _mm256_castps256_ps128(f));
            if (pair)
                _mm_storeu_ps(o + 3, high_lane(f));
        }
    }

    /* edges u = 0 (P_0b) and u = 1 (P_3b), row by row: u = 0 stores three
     * (its spill would land on the interior), u = 1 four, its spill
     * landing on the next row's u = 0 point or, last, on a corner */
    {
        border_pair_regs e = border_pair_from(lane_pair(p[0][0], p[3][0]), lane_pair(p[0][1], p[3][1]),
                                              lane_pair(p[0][2], p[3][2]), lane_pair(p[0][3], p[3][3]));
        __m256 cols[FD_SMALL + 1];
        border_pair_points(&e, wv, nv, cols);
        for (uint32_t t = 1; t < nv; t++) {
            float *o = pos + (size_t)t * stride;
            store3(o, _mm256_castps256_ps128(cols[t]));
            _mm_storeu_ps(o + (size_t)nu * 3, high_lane(cols[t]));
        }
    }
    /* the corners are the control points themselves */
    store3(pos, _mm_load_ps(p[0][0]));
    store3(pos + (size_t)nu * 3, _mm_load_ps(p[3][0]));
    store3(last, _mm_load_ps(p[0][3]));
    store3(last + (size_t)nu * 3, _mm_load_ps(p[3][3]));
}

/* N = 8, the common small level, gets its own copy of the kernel with the
 * sizes constant: every loop unrolls and every offset is fixed. The same
 * operations in the same order, so the same bits as the general copy. */
__attribute__((target("avx"))) static void grid_small(const weight_table *wu, const weight_table *wv, const double *cp,
                                                      float *pos)
{
    if (wu->n == 8 && wv->n == 8)
        grid_small_n(wu, wv, 8, 8, cp, pos);
    else
        grid_small_n(wu, wv, wu->n, wv->n, cp, pos);
}
#endif

/* The partial derivatives' grids (for normals) through the row-wise kernel:
 * d/du is the hodograph of the control polygon in u, raised back to degree
 * 3; d/dv differentiates each control curve. */
static void grid_derivatives(const weight_table *wu, uint32_t nv, const double *cp, float *du, float *dv)
{
    double c[4][12], cu[4][12], cv[4][12];
    patch_control_curves(cp, c);
    for (int q = 0; q < 4; q++)
        for (int d = 0; d < 3; d++) {
            double h0 = 3 * (c[q][3 + d] - c[q][d]), h1 = 3 * (c[q][6 + d] - c[q][3 + d]),
                   h2 = 3 * (c[q][9 + d] - c[q][6 + d]);
            cu[q][d] = h0;
            cu[q][3 + d] = (h0 + 2 * h1) / 3;
            cu[q][6 + d] = (2 * h1 + h2) / 3;
            cu[q][9 + d] = h2;
        }
    for (int l = 0; l < 12; l++) {
        cv[0][l] = c[1][l];
        cv[1][l] = 2 * c[2][l];
        cv[2][l] = 3 * c[3][l];
        cv[3][l] = 0;
    }
    fd_grid((const double(*)[12])cu, NULL, NULL, wu, nv, true, du);
    fd_grid((const double(*)[12])cv, NULL, NULL, wu, nv, true, dv);
}

/* Grid of (nu+1) x (nv+1) points of one patch, row k (v = k/nv) contiguous:
 * pos[(k * (nu+1) + i) * 3]. Small grids take grid_small; otherwise fd_grid
 * forward-differences all columns down the rows at once, from row 0
 * evaluated as the v = 0 edge, and the rest of the border is then evaluated
 * exactly. du and dv (both or neither) receive the partial derivatives. */
static void grid_forward_difference(const fd_plan *plan, const double *cp, float *pos, float *du, float *dv)
{
    const weight_table *wu = &plan->wu, *wv = plan->wv;
    uint32_t nv = wv->n;
#if defined(FD_HAVE_AVX_KERNEL)
    if (plan->avx && wu->n <= FD_SMALL && nv <= FD_SMALL) {
        grid_small(wu, wv, cp, pos);
        if (du)
            grid_derivatives(wu, nv, cp, du, dv);
        return;
    }
#endif
    float p[4][4][4];
    border_curve e[4];
    fd_state first;
    patch_controls_f(cp, p);
    border_curves((const float(*)[4][4])p, e);
    first_state((const float(*)[4][4])p, &e[0], nv, first);
    double c[4][12];
    if (nv < 4 || nv > fd_rows_per_block(nv))
        patch_control_curves(cp, c);
    fd_grid((const double(*)[12])c, (const float(*)[16])first, e[0].anchor, wu, nv, false, pos);
    grid_exact_edges(e, wu, wv, pos);
    if (du)
        grid_derivatives(wu, nv, cp, du, dv);
}

/* The same grid by a direct method per point (for comparison and checks). */
static void grid_direct(const double *cp, uint32_t nu, uint32_t nv, geo_eval_method method, float *pos)
{
    uint32_t cols = nu + 1;
    double power[4][4][3]; /* power[a][b]: coefficient of u^a v^b */
    if (method == GEO_EVAL_HORNER) {
        double tmp[4][12];
        for (int i = 0; i < 4; i++) /* along v for each i */
            geo_bezier_to_power(cp + i * 12, 3, tmp[i]);
        for (int b = 0; b < 4; b++) {
            double col[12], pc[12];
            for (int i = 0; i < 4; i++)
                memcpy(col + i * 3, tmp[i] + b * 3, 3 * sizeof(double));
            geo_bezier_to_power(col, 3, pc);
            for (int a = 0; a < 4; a++)
                memcpy(power[a][b], pc + a * 3, 3 * sizeof(double));
        }
    }
    for (uint32_t k = 0; k <= nv; k++) {
        double v = (double)k / nv, row[12];
        if (method == GEO_EVAL_HORNER)
            for (int a = 0; a < 4; a++)
                for (int d = 0; d < 3; d++)
                    row[a * 3 + d] = ((power[a][3][d] * v + power[a][2][d]) * v + power[a][1][d]) * v + power[a][0][d];
        for (uint32_t i = 0; i <= nu; i++) {
            double u = (double)i / nu, p[3];
            if (method == GEO_EVAL_HORNER) {
                geo_power_eval_horner(row, 3, u, p);
            } else if (method == GEO_EVAL_CASTELJAU) {
                double q[12];
                for (int r = 0; r < 4; r++)
                    geo_bezier_eval_casteljau(cp + r * 12, 3, v, q + r * 3);
                geo_bezier_eval_casteljau(q, 3, u, p);
            } else {
                patch_eval_direct(cp, u, v, p, NULL, NULL);
            }
            float *o = pos + ((size_t)k * cols + i) * 3;
            o[0] = (float)p[0];
            o[1] = (float)p[1];
            o[2] = (float)p[2];
        }
    }
}

/* grid_exact_edges with its own weight tables, for the direct methods. */
static void grid_exact_edges_n(const double *cp, uint32_t nu, uint32_t nv, float *pos)
{
    weight_table wu, wv;
    weight_table_init(&wu, nu);
    weight_table_init(&wv, nv);
    float p[4][4][4];
    border_curve e[4];
    patch_controls_f(cp, p);
    border_curves((const float(*)[4][4])p, e);
    grid_exact_edges(e, &wu, &wv, pos);
}

/* Output under construction in plain arrays sized from the estimate up
 * front (no growth, no per-element calls), handed to a geo_mesh at the end. */
typedef struct mesh_builder {
    welder weld;
    bool use_weld;
    uint32_t nv, nf, ni;
    float *pos, *normal_sum, *uv; /* 3, 3, 2 per vertex; normal_sum/uv may be NULL */
    uint32_t *idx;
    uint8_t *face_size;
    uint32_t *map; /* grid point -> vertex, scratch */
    uint32_t degenerate_faces;
} mesh_builder;

static geo_status builder_init(mesh_builder *b, uint64_t vertices, uint64_t faces, uint64_t corners, bool normals,
                               bool uvs, uint64_t grid, bool weld, uint64_t weld_expected)
{
    memset(b, 0, sizeof *b);
    b->use_weld = weld;
    b->pos = malloc((size_t)vertices * 12 + 12);
    b->normal_sum = normals ? malloc((size_t)vertices * 12 + 12) : NULL;
    b->uv = uvs ? malloc((size_t)vertices * 8 + 8) : NULL;
    b->idx = malloc((size_t)corners * 4 + 4);
    b->face_size = malloc((size_t)faces + 1);
    b->map = malloc((size_t)grid * 4 + 4);
    if (!b->pos || (normals && !b->normal_sum) || (uvs && !b->uv) || !b->idx || !b->face_size || !b->map)
        return geo_fail_oom();
    return weld ? welder_init(&b->weld, weld_expected) : GEO_OK;
}

static void builder_free(mesh_builder *b)
{
    free(b->pos);
    free(b->normal_sum);
    free(b->uv);
    free(b->idx);
    free(b->face_size);
    free(b->map);
    free(b->weld.slots);
    memset(b, 0, sizeof *b);
}

static void push_face(mesh_builder *b, const uint32_t *c, uint32_t n)
{
    memcpy(b->idx + b->ni, c, n * sizeof(uint32_t));
    b->ni += n;
    b->face_size[b->nf++] = (uint8_t)n;
}

/* The faces of a cell once corners repeated by collapsed edges are
 * dropped, a quad split in two if asked: their corners in f, size[k] of
 * face k; faces that vanished are counted into *vanished. Returns how many
 * faces remain (0, 1 or 2). */
static uint32_t cell_faces(const uint32_t *c, uint32_t n, bool split_quads, uint32_t f[2][4], uint32_t size[2],
                           uint32_t *vanished)
{
    uint32_t u[4], m = 0;
    for (uint32_t k = 0; k < n; k++) {
        bool dup = false;
        for (uint32_t q = 0; q < m; q++)
            dup = dup || u[q] == c[k];
        if (!dup)
            u[m++] = c[k];
    }
    if (m < 3) {
        (*vanished)++;
        return 0;
    }
    if (m == 4 && split_quads) {
        uint32_t t[2][4] = {{u[0], u[1], u[2]}, {u[0], u[2], u[3]}};
        memcpy(f, t, sizeof t);
        size[0] = size[1] = 3;
        return 2;
    }
    if (m == 3 && n == 4 && split_quads)
        (*vanished)++; /* a quad with one collapsed side: one of its triangles vanished */
    memcpy(f[0], u, m * sizeof *u);
    size[0] = m;
    return 1;
}

static void add_cell(mesh_builder *b, const uint32_t *c, uint32_t n, bool split_quads)
{
    uint32_t f[2][4], size[2], faces = cell_faces(c, n, split_quads, f, size, &b->degenerate_faces);
    for (uint32_t k = 0; k < faces; k++)
        push_face(b, f[k], size[k]);
}

/* Adds a grid point as a vertex; border points go through the welder. */
static void emit_vertex(mesh_builder *b, const float *p, const float *n, const float *uv, bool border, uint32_t *index)
{
    uint32_t *slot = border && b->use_weld ? weld_slot(&b->weld, b->pos, p) : NULL;
    if (slot && *slot) {
        *index = *slot - 1;
        if (n) {
            float *sum = b->normal_sum + (size_t)*index * 3;
            sum[0] += n[0];
            sum[1] += n[1];
            sum[2] += n[2];
        }
        return;
    }
    uint32_t v = b->nv++;
    memcpy(b->pos + (size_t)v * 3, p, 12);
    if (n)
        memcpy(b->normal_sum + (size_t)v * 3, n, 12);
    if (uv)
        memcpy(b->uv + (size_t)v * 2, uv, 8);
    if (slot)
        *slot = v + 1;
    *index = v;
}

static geo_status builder_finish(mesh_builder *b, geo_mesh **out)
{
    geo_mesh *m;
    geo_status s = geo_mesh_create(NULL, &m);
    if (!s)
        s = geo_mesh_reserve(m, b->nv, b->nf, b->ni);
    if (!s)
        s = geo_mesh_add_vertices(m, b->nv, NULL);
    if (!s)
        s = geo_mesh_enable_attributes(m, (b->normal_sum ? GEO_ATTR_NORMAL : 0u) | (b->uv ? GEO_ATTR_UV : 0u));
    if (s) {
        geo_mesh_destroy(m);
        return s;
    }
    memcpy(m->positions, b->pos, (size_t)b->nv * 12);
    if (b->uv)
        memcpy(m->uvs, b->uv, (size_t)b->nv * 8);
    if (b->normal_sum)
        for (uint32_t v = 0; v < b->nv; v++) {
            const float *n = b->normal_sum + (size_t)v * 3;
            double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
            double inv = len > 0 ? 1.0 / len : 0.0;
            for (int d = 0; d < 3; d++)
                m->normals[(size_t)v * 3 + d] = (float)(n[d] * inv);
        }
    /* faces in runs of equal size, one bulk call each */
    uint32_t f = 0, c = 0;
    while (f < b->nf && !s) {
        uint32_t run = 1, size = b->face_size[f];
        while (f + run < b->nf && b->face_size[f + run] == size)
            run++;
        s = geo_mesh_add_faces(m, b->idx + c, run, size);
        f += run;
        c += run * size;
    }
    if (s) {
        geo_mesh_destroy(m);
        return s;
    }
    *out = m;
    return GEO_OK;
}

/* Output arrays are written once, front to back, right after allocation.
 * Fresh pages of a large block fault in one 4 KB page at a time, which on a
 * virtual machine costs more than computing their contents; transparent
 * huge pages make that one fault per 2 MB. Advised only for the C library's
 * allocator, whose blocks are plain anonymous memory. */
static void *output_alloc(const geo_allocator *a, size_t bytes)
{
    void *p = geo_alloc(a, bytes);
#if defined(MADV_HUGEPAGE)
    const uintptr_t huge = (uintptr_t)2 << 20;
    if (p && !a && bytes >= 4 * huge) {
        uintptr_t lo = ((uintptr_t)p + huge - 1) & ~(huge - 1), hi = ((uintptr_t)p + bytes) & ~(huge - 1);
        if (hi > lo)
            (void)madvise((void *)lo, (size_t)(hi - lo), MADV_HUGEPAGE);
    }
#endif
    return p;
}

/* The output mesh, allocated at its exact final size and written in place.
 * With mesh == NULL the same calls only count faces and corners, which
 * gives those exact sizes before anything is allocated. */
typedef struct mesh_writer {
    geo_mesh *mesh;
    bool split_quads;
    uint64_t nf, ni; /* faces and corners so far */
    uint32_t degenerate_faces;
    /* border vertices 0..border-1: normals summed over the patches and
     * points that meet there; whether the first one's position is in */
    uint32_t border;
    double *normal_sum;
    uint8_t *written;
} mesh_writer;

static geo_status writer_init(mesh_writer *b, uint32_t vertices, uint32_t border, bool normals, bool uvs)
{
    uint32_t faces = (uint32_t)b->nf, corners = (uint32_t)b->ni; /* checked by the caller */
    bool split = b->split_quads;
    memset(b, 0, sizeof *b);
    b->split_quads = split;
    b->border = border;
    geo_status s = geo_mesh_create(NULL, &b->mesh);
    if (s)
        return s;
    geo_mesh *m = b->mesh;
    /* replace create's small arrays by exactly sized ones; the capacities
     * keep describing them, so geo_mesh_destroy frees them on any path */
    geo_free(m->allocator, m->face_offsets, ((size_t)m->face_capacity + 1) * 4);
    m->face_capacity = faces;
    m->vertex_capacity = vertices;
    m->index_capacity = corners > 0 ? corners : 1;
    m->face_offsets = output_alloc(m->allocator, ((size_t)faces + 1) * 4);
    m->indices = output_alloc(m->allocator, (size_t)m->index_capacity * 4);
    m->positions = output_alloc(m->allocator, (size_t)vertices * 12);
    m->normals = normals ? output_alloc(m->allocator, (size_t)vertices * 12) : NULL;
    m->uvs = uvs ? output_alloc(m->allocator, (size_t)vertices * 8) : NULL;
    b->normal_sum = normals ? calloc((size_t)border * 3 + 3, sizeof(double)) : NULL;
    b->written = calloc((size_t)border + 1, 1);
    if (!m->face_offsets || !m->indices || !m->positions || (normals && (!m->normals || !b->normal_sum)) ||
        (uvs && !m->uvs) || !b->written)
        return geo_fail_oom();
    m->face_offsets[0] = 0;
    return GEO_OK;
}

static void writer_free(mesh_writer *b)
{
    geo_mesh_destroy(b->mesh);
    free(b->normal_sum);
    free(b->written);
    memset(b, 0, sizeof *b);
}

static void writer_face(mesh_writer *b, const uint32_t *c, uint32_t n)
{
    if (b->mesh) {
        memcpy(b->mesh->indices + b->ni, c, n * sizeof(uint32_t));
        b->mesh->face_offsets[b->nf + 1] = (uint32_t)(b->ni + n);
    }
    b->ni += n;
    b->nf++;
}

/* Adds a cell's face(s), dropping corners repeated by collapsed edges. */
static void writer_cell(mesh_writer *b, const uint32_t *c, uint32_t n)
{
    if (n == 4 && b->split_quads && c[0] != c[1] && c[0] != c[2] && c[0] != c[3] && c[1] != c[2] && c[1] != c[3] &&
        c[2] != c[3]) {
        uint32_t t[6] = {c[0], c[1], c[2], c[0], c[2], c[3]};
        writer_face(b, t, 3);
        writer_face(b, t + 3, 3);
        return;
    }
    uint32_t f[2][4], size[2], faces = cell_faces(c, n, b->split_quads, f, size, &b->degenerate_faces);
    for (uint32_t q = 0; q < faces; q++)
        writer_face(b, f[q], size[q]);
}

/* A border grid point's contribution to its vertex: the first point to
 * reach a vertex gives its position (and uv); normals add up. */
static void writer_vertex(mesh_writer *b, uint32_t v, const float *p, const float *n, const float *uv)
{
    geo_mesh *m = b->mesh;
    if (!b->written[v]) {
        b->written[v] = 1;
        memcpy(m->positions + (size_t)v * 3, p, 12);
        if (uv)
            memcpy(m->uvs + (size_t)v * 2, uv, 8);
    }
    if (n)
        for (int d = 0; d < 3; d++)
            b->normal_sum[(size_t)v * 3 + d] += n[d];
}

static geo_status writer_finish(mesh_writer *b, uint32_t vertices, geo_mesh **out)
{
    geo_mesh *m = b->mesh;
    if (b->normal_sum)
        for (uint32_t v = 0; v < b->border; v++) {
            const double *n = b->normal_sum + (size_t)v * 3;
            double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            double inv = len > 0 ? 1.0 / len : 0.0;
            for (int d = 0; d < 3; d++)
                m->normals[(size_t)v * 3 + d] = (float)(n[d] * inv);
        }
    m->vertex_count = vertices;
    m->face_count = (uint32_t)b->nf;
    *out = m;
    b->mesh = NULL;
    return GEO_OK;
}

/* Vertex ids of one patch's grid points: the border from the edge_welder (or
 * the patch's own block), the interior as ibase + k * istride + i. */
typedef struct patch_ids {
    uint32_t nu, nv;
    const uint32_t *row0, *row_last, *col0, *col_last; /* k = 0, k = nv (nu+1 each); i = 0, i = nu (nv+1 each) */
    int64_t ibase, istride;
    bool all_distinct; /* unwelded: every cell has four distinct corners */
} patch_ids;

static uint32_t vertex_at(const patch_ids *g, uint32_t i, uint32_t k)
{
    if (k == 0)
        return g->row0[i];
    if (k == g->nv)
        return g->row_last[i];
    if (i == 0)
        return g->col0[k];
    if (i == g->nu)
        return g->col_last[k];
    return (uint32_t)(g->ibase + (int64_t)k * g->istride + i);
}

/* The patch's cells row by row; a cell whose corners are all interior (or
 * all distinct, unwelded) is written straight from the index arithmetic,
 * the others go through writer_cell. Counts only when b->mesh is NULL. */
static void emit_cells(mesh_writer *b, const patch_ids *g, bool flip)
{
    uint32_t nu = g->nu, nv = g->nv, per = b->split_quads ? 2 : 1, corners = b->split_quads ? 6 : 4;
    for (uint32_t k = 0; k < nv; k++) {
        uint32_t lo = 0, hi = 0; /* [lo, hi): the fast cells of this row */
        if (g->all_distinct) {
            hi = nu;
        } else if (k > 0 && k + 1 < nv && nu > 2) {
            lo = 1;
            hi = nu - 1;
        }
        for (uint32_t i = 0; i < nu; i++) {
            if (i == lo && hi > lo) {
                if (!b->mesh) {
                    b->nf += (hi - lo) * per;
                    b->ni += (hi - lo) * corners;
                } else {
                    uint32_t *idx = b->mesh->indices + b->ni, *off = b->mesh->face_offsets + b->nf + 1;
                    uint32_t o = (uint32_t)b->ni;
                    uint32_t a = (uint32_t)(g->ibase + (int64_t)k * g->istride), up = (uint32_t)g->istride;
                    for (uint32_t q = lo; q < hi; q++) {
                        /* (u, v) order: du x dv is the face normal's direction */
                        uint32_t c0 = a + q, c1 = a + q + 1, c2 = a + up + q + 1, c3 = a + up + q;
                        if (flip) {
                            uint32_t t = c1;
                            c1 = c3;
                            c3 = t;
                        }
                        if (b->split_quads) {
                            idx[0] = c0, idx[1] = c1, idx[2] = c2, idx[3] = c0, idx[4] = c2, idx[5] = c3;
                            off[0] = o + 3, off[1] = o + 6;
                            idx += 6, off += 2, o += 6;
                        } else {
                            idx[0] = c0, idx[1] = c1, idx[2] = c2, idx[3] = c3;
                            off[0] = o + 4;
                            idx += 4, off += 1, o += 4;
                        }
                    }
                    b->nf += (hi - lo) * per;
                    b->ni = o;
                }
                i = hi - 1;
                continue;
            }
            uint32_t c[4] = {vertex_at(g, i, k), vertex_at(g, i + 1, k), vertex_at(g, i + 1, k + 1),
                             vertex_at(g, i, k + 1)};
            if (flip) {
                uint32_t t = c[1];
                c[1] = c[3];
                c[3] = t;
            }
            writer_cell(b, c, 4);
        }
    }
}

/* Border and interior ids of patch p (ids: 2 (nu+1) + 2 (nv+1) scratch). */
static void patch_ids_init(patch_ids *g, const edge_welder *w, uint32_t p, uint32_t nu, uint32_t nv, uint32_t block_first,
                           uint32_t *ids)
{
    uint32_t *r0 = ids, *r1 = r0 + nu + 1, *c0 = r1 + nu + 1, *c1 = c0 + nv + 1;
    g->nu = nu;
    g->nv = nv;
    g->row0 = r0;
    g->row_last = r1;
    g->col0 = c0;
    g->col_last = c1;
    g->all_distinct = w == NULL;
    if (w) {
        edge_welder_ids(w, p, 0, nu, r0);
        edge_welder_ids(w, p, 1, nu, r1);
        edge_welder_ids(w, p, 2, nv, c0);
        edge_welder_ids(w, p, 3, nv, c1);
        g->istride = (int64_t)nu - 1;
        g->ibase = (int64_t)w->interior_first[p] - g->istride - 1;
    } else {
        uint32_t cols = nu + 1;
        for (uint32_t i = 0; i <= nu; i++) {
            r0[i] = block_first + i;
            r1[i] = block_first + nv * cols + i;
        }
        for (uint32_t k = 0; k <= nv; k++) {
            c0[k] = block_first + k * cols;
            c1[k] = block_first + k * cols + nu;
        }
        g->istride = cols;
        g->ibase = block_first;
    }
}

/* Unit normal of grid point i of row k from the partial derivatives, as
 * patch_normal gives it (its inner fallback where they vanish); true when
 * it took the fallback. */
static bool normal_exact(const double *cp, const float *a, const float *c, uint32_t i, uint32_t k, uint32_t nu,
                         uint32_t nv, double scale2, double sign, float *out)
{
    double x = (double)a[1] * c[2] - (double)a[2] * c[1], y = (double)a[2] * c[0] - (double)a[0] * c[2],
           z = (double)a[0] * c[1] - (double)a[1] * c[0];
    double len2 = x * x + y * y + z * z;
    if (len2 > 1e-20 * scale2 * scale2) {
        double inv = 1.0 / sqrt(len2);
        out[0] = (float)(sign * (x * inv));
        out[1] = (float)(sign * (y * inv));
        out[2] = (float)(sign * (z * inv));
        return false;
    }
    double da[3] = {a[0], a[1], a[2]}, dc[3] = {c[0], c[1], c[2]}, n[3];
    patch_normal(cp, (double)i / nu, (double)k / nv, da, dc, scale2, n);
    out[0] = (float)(sign * n[0]);
    out[1] = (float)(sign * n[1]);
    out[2] = (float)(sign * n[2]);
    return true;
}

#if defined(__SSE2__)
/* x0 y0 z0 x1 | y1 z1 x2 y2 | z2 x3 y3 z3 -> x0..x3, y0..y3, z0..z3 and back. */
static void xyz4_split(const float *p, __m128 *x, __m128 *y, __m128 *z)
{
    __m128 a0 = _mm_loadu_ps(p), a1 = _mm_loadu_ps(p + 4), a2 = _mm_loadu_ps(p + 8);
    __m128 u = _mm_shuffle_ps(a1, a2, _MM_SHUFFLE(0, 1, 0, 2));
    *x = _mm_shuffle_ps(a0, u, _MM_SHUFFLE(2, 0, 3, 0));
    __m128 p01 = _mm_shuffle_ps(a0, a1, _MM_SHUFFLE(0, 0, 1, 1)), q01 = _mm_shuffle_ps(a1, a2, _MM_SHUFFLE(2, 2, 3, 3));
    *y = _mm_shuffle_ps(p01, q01, _MM_SHUFFLE(2, 0, 2, 0));
    __m128 p02 = _mm_shuffle_ps(a0, a1, _MM_SHUFFLE(1, 1, 2, 2));
    *z = _mm_shuffle_ps(p02, a2, _MM_SHUFFLE(3, 0, 2, 0));
}

static void xyz4_join(__m128 x, __m128 y, __m128 z, float *p)
{
    __m128 xy_lo = _mm_unpacklo_ps(x, y), zx = _mm_shuffle_ps(z, x, _MM_SHUFFLE(1, 1, 0, 0));
    __m128 yz = _mm_shuffle_ps(y, z, _MM_SHUFFLE(1, 1, 1, 1)), xy_hi = _mm_unpackhi_ps(x, y);
    __m128 zx3 = _mm_shuffle_ps(z, x, _MM_SHUFFLE(3, 3, 2, 2)), yz3 = _mm_shuffle_ps(y, z, _MM_SHUFFLE(3, 3, 3, 3));
    _mm_storeu_ps(p, _mm_shuffle_ps(xy_lo, zx, _MM_SHUFFLE(2, 0, 1, 0)));
    _mm_storeu_ps(p + 4, _mm_shuffle_ps(yz, xy_hi, _MM_SHUFFLE(1, 0, 2, 0)));
    _mm_storeu_ps(p + 8, _mm_shuffle_ps(zx3, yz3, _MM_SHUFFLE(2, 0, 2, 0)));
}
#endif

/* Unit normals of grid points i0..i1-1 of row k; returns how many took
 * patch_normal's fallback. Four points at a time in float where the
 * derivatives are far from parallel (an angle over 0.57 degrees keeps the
 * float cross product's cancellation error under 1e-5 of its length); the
 * rest, where the fallback may apply, exactly in double. */
static uint32_t normals_row(const double *cp, const float *du, const float *dv, uint32_t k, uint32_t i0, uint32_t i1,
                            uint32_t nu, uint32_t nv, double scale2, double sign, float *out)
{
    size_t row = (size_t)k * (nu + 1);
    uint32_t degenerate = 0, i = i0;
#if defined(__SSE2__)
    double small = 1e-20 * scale2 * scale2;
    /* float's range: below it the double path decides */
    __m128 floor2 = _mm_set1_ps(small > 1e-30 ? (float)(small * 4) : 1e-30f);
    __m128 rel = _mm_set1_ps(1e-4f), sgn = _mm_set1_ps((float)sign);
    for (; i + 4 <= i1; i += 4, out += 12) {
        __m128 ax, ay, az, cx, cy, cz;
        xyz4_split(du + (row + i) * 3, &ax, &ay, &az);
        xyz4_split(dv + (row + i) * 3, &cx, &cy, &cz);
        __m128 nx = _mm_sub_ps(_mm_mul_ps(ay, cz), _mm_mul_ps(az, cy));
        __m128 ny = _mm_sub_ps(_mm_mul_ps(az, cx), _mm_mul_ps(ax, cz));
        __m128 nz = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
        __m128 len2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(nx, nx), _mm_mul_ps(ny, ny)), _mm_mul_ps(nz, nz));
        __m128 a2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(ax, ax), _mm_mul_ps(ay, ay)), _mm_mul_ps(az, az));
        __m128 c2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(cx, cx), _mm_mul_ps(cy, cy)), _mm_mul_ps(cz, cz));
        __m128 good = _mm_and_ps(_mm_cmpgt_ps(len2, floor2), _mm_cmpgt_ps(len2, _mm_mul_ps(rel, _mm_mul_ps(a2, c2))));
        __m128 inv = _mm_div_ps(sgn, _mm_sqrt_ps(len2));
        xyz4_join(_mm_mul_ps(nx, inv), _mm_mul_ps(ny, inv), _mm_mul_ps(nz, inv), out);
        int mask = _mm_movemask_ps(good);
        for (int q = 0; q < 4 && mask != 15; q++)
            if (!(mask >> q & 1))
                degenerate += normal_exact(cp, du + (row + i + q) * 3, dv + (row + i + q) * 3, i + q, k, nu, nv,
                                           scale2, sign, out + q * 3);
    }
#endif
    for (; i < i1; i++, out += 3)
        degenerate += normal_exact(cp, du + (row + i) * 3, dv + (row + i) * 3, i, k, nu, nv, scale2, sign, out);
    return degenerate;
}

geo_status geo_patch_set_tessellate(const geo_patch_set *set, const geo_tessellate_options *options, geo_mesh **out,
                                    geo_tessellate_stats *stats)
{
    *out = NULL;
    geo_tessellate_options o = options ? *options : geo_tessellate_options_default();
    geo_tessellate_stats st;
    memset(&st, 0, sizeof st);
    uint64_t limit = o.max_vertices ? o.max_vertices : DEFAULT_MAX_VERTICES;
    if (limit > UINT32_MAX) /* 32-bit indices */
        limit = UINT32_MAX;
    bool adaptive = o.tolerance > 0;
    if (!(o.tolerance >= 0) || !isfinite(o.tolerance))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "tessellate: tolerance must be a finite value >= 0");
    if (!adaptive && o.level == 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "tessellate: level must be at least 1");
    if (set->patch_count == 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "tessellate: no patches");
    for (uint64_t i = 0; i < (uint64_t)set->patch_count * 48; i++)
        if (!isfinite(set->control[i]))
            return geo_fail(GEO_ERR_INVALID_DATA, "tessellate: patch %llu has a non-finite control point",
                            (unsigned long long)(i / 48));
    uint32_t cap = adaptive ? (o.level ? o.level : 256) : o.level;
    /* Estimate first: refuse before allocating anything big. */
    if (!adaptive && geo_patch_set_estimate(set, o.level) > limit)
        return geo_fail(GEO_ERR_LIMIT,
                        "tessellate: level %u gives %llu vertices for %u patches (limit %llu); use a lower level",
                        o.level, (unsigned long long)geo_patch_set_estimate(set, o.level), set->patch_count,
                        (unsigned long long)limit);
    uint32_t *steps = malloc((size_t)set->patch_count * 2 * sizeof(uint32_t));
    if (!steps)
        return geo_fail_oom();
    geo_status s = GEO_OK;
    if (adaptive)
        s = plan_adaptive(set, o.tolerance, cap, steps);
    else
        for (uint32_t i = 0; i < set->patch_count * 2; i++)
            steps[i] = o.level;
    uint64_t total = 0, max_grid = 0;
    uint32_t max_steps_any = 0;
    st.min_steps = UINT32_MAX;
    for (uint32_t p = 0; p < set->patch_count && !s; p++) {
        uint64_t g = ((uint64_t)steps[2 * p] + 1) * ((uint64_t)steps[2 * p + 1] + 1);
        total += g;
        max_grid = g > max_grid ? g : max_grid;
        for (int d = 0; d < 2; d++) {
            st.min_steps = steps[2 * p + d] < st.min_steps ? steps[2 * p + d] : st.min_steps;
            st.max_steps = steps[2 * p + d] > st.max_steps ? steps[2 * p + d] : st.max_steps;
        }
    }
    max_steps_any = st.max_steps;
    if (!s && total > limit)
        s = geo_fail(GEO_ERR_LIMIT, "tessellate: tolerance %g needs %llu vertices (limit %llu)", o.tolerance,
                     (unsigned long long)total, (unsigned long long)limit);
    if (s) {
        free(steps);
        return s;
    }

    double t0 = cpu_seconds();
    bool normals = !o.no_normals, weld = !o.no_weld;
    edge_welder w;
    memset(&w, 0, sizeof w);
    mesh_writer b;
    memset(&b, 0, sizeof b);
    b.split_quads = !o.quads;
    /* total <= limit <= 2^32 here, so these sizes cannot overflow */
    uint32_t *ids = malloc(((size_t)max_steps_any + 1) * 4 * sizeof(uint32_t));
    size_t grid_bytes = (size_t)max_grid * 3 * sizeof(float);
    float *pos = malloc(grid_bytes);
    float *du = normals ? malloc(grid_bytes) : NULL;
    float *dv = normals ? malloc(grid_bytes) : NULL;
    float *row_normals = normals ? malloc(((size_t)max_steps_any + 1) * 3 * sizeof(float)) : NULL;
    fd_plan *plan = o.method == GEO_EVAL_FORWARD_DIFFERENCE ? malloc(sizeof *plan) : NULL;
    if (!ids || !pos || (normals && (!du || !dv || !row_normals)) ||
        (o.method == GEO_EVAL_FORWARD_DIFFERENCE && !plan))
        s = geo_fail_oom();
    if (!s && weld)
        s = edge_welder_init(&w, set, steps);
    uint32_t vertex_count = weld ? w.vertex_count : (uint32_t)total;
    /* exact face and corner counts: the cell pass without a mesh */
    patch_ids g;
    for (uint32_t p = 0, first = 0; p < set->patch_count && !s; p++) {
        uint32_t nu = steps[2 * p], nv = steps[2 * p + 1];
        patch_ids_init(&g, weld ? &w : NULL, p, nu, nv, first, ids);
        first += (nu + 1) * (nv + 1);
        emit_cells(&b, &g, o.flip);
    }
    if (!s && b.ni > UINT32_MAX)
        s = geo_fail(GEO_ERR_LIMIT, "tessellate: %llu face corners exceed the 32-bit limit",
                     (unsigned long long)b.ni);
    if (!s)
        s = writer_init(&b, vertex_count, weld ? w.border_vertices : 0, normals, o.uvs);
    geo_mesh *m = b.mesh;
    double sign = o.flip ? -1.0 : 1.0;
    for (uint32_t p = 0, first = 0; p < set->patch_count && !s; p++) {
        const double *cp = set->control + (size_t)p * 48;
        uint32_t nu = steps[2 * p], nv = steps[2 * p + 1], cols = nu + 1;
        if (o.method == GEO_EVAL_FORWARD_DIFFERENCE) {
            /* adaptive step counts change from patch to patch; uniform ones never */
            if (p == 0 || nu != plan->wu.n || nv != plan->wv->n)
                fd_plan_init(plan, nu, nv);
            grid_forward_difference(plan, cp, pos, du, dv);
        } else {
            grid_direct(cp, nu, nv, o.method, pos);
            grid_exact_edges_n(cp, nu, nv, pos);
            if (normals)
                for (uint32_t k = 0; k <= nv; k++)
                    for (uint32_t i = 0; i <= nu; i++) {
                        double pp[3], a[3], c[3];
                        patch_eval_direct(cp, (double)i / nu, (double)k / nv, pp, a, c);
                        for (int d = 0; d < 3; d++) {
                            du[((size_t)k * cols + i) * 3 + d] = (float)a[d];
                            dv[((size_t)k * cols + i) * 3 + d] = (float)c[d];
                        }
                    }
        }
        st.points_evaluated += (uint64_t)cols * (nv + 1);
        double scale2 = normals ? patch_scale2(cp) : 0;
        patch_ids_init(&g, weld ? &w : NULL, p, nu, nv, first, ids);
        first += cols * (nv + 1);
        /* the rows' own points (interior; all of them unwelded) straight into the mesh */
        uint32_t k0 = weld ? 1 : 0, k1 = weld ? nv : nv + 1, i0 = weld ? 1 : 0, i1 = weld ? nu : nu + 1;
        for (uint32_t k = k0; k < k1 && i1 > i0; k++) {
            size_t v = (size_t)(g.ibase + (int64_t)k * g.istride + i0);
            memcpy(m->positions + v * 3, pos + ((size_t)k * cols + i0) * 3, (size_t)(i1 - i0) * 12);
            if (normals)
                st.degenerate_normals += normals_row(cp, du, dv, k, i0, i1, nu, nv, scale2, sign, m->normals + v * 3);
            if (o.uvs)
                for (uint32_t i = i0; i < i1; i++) {
                    m->uvs[(v + i - i0) * 2] = (float)i / nu;
                    m->uvs[(v + i - i0) * 2 + 1] = (float)k / nv;
                }
        }
        /* welded border points in grid order, so the first to reach a vertex is the grid's first */
        for (uint32_t k = 0; k <= nv && weld; k++) {
            bool full = k == 0 || k == nv;
            for (uint32_t i = 0; i <= nu; i = full || i == nu ? i + 1 : nu) {
                float *nf = row_normals, uv[2] = {(float)i / nu, (float)k / nv};
                if (normals)
                    st.degenerate_normals += normals_row(cp, du, dv, k, i, i + 1, nu, nv, scale2, sign, nf);
                writer_vertex(&b, vertex_at(&g, i, k), pos + ((size_t)k * cols + i) * 3, normals ? nf : NULL,
                            o.uvs ? uv : NULL);
            }
        }
        emit_cells(&b, &g, o.flip);
    }
    if (!s)
        s = writer_finish(&b, vertex_count, &m);
    st.seconds = cpu_seconds() - t0;
    st.degenerate_faces_dropped = b.degenerate_faces;
    free(plan);
    free(pos);
    free(du);
    free(dv);
    free(row_normals);
    free(ids);
    free(steps);
    edge_welder_free(&w);
    writer_free(&b);
    if (s)
        return s;
    st.vertices = m->vertex_count;
    st.faces = m->face_count;
    if (stats)
        *stats = st;
    *out = m;
    return GEO_OK;
}

geo_status geo_patch_grids(const geo_patch_set *set, uint32_t first, uint32_t count, uint32_t nu, uint32_t nv,
                           geo_eval_method method, float *positions)
{
    if (first > set->patch_count || count > set->patch_count - first || nu == 0 || nv == 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "patch grid: patches %u..+%u of %u, %u x %u steps", first, count,
                        set->patch_count, nu, nv);
    size_t per = (size_t)(nu + 1) * (nv + 1) * 3;
    if (method == GEO_EVAL_FORWARD_DIFFERENCE) {
        fd_plan plan;
        fd_plan_init(&plan, nu, nv);
        for (uint32_t p = 0; p < count; p++)
            grid_forward_difference(&plan, set->control + (size_t)(first + p) * 48, positions + per * p, NULL, NULL);
    } else {
        for (uint32_t p = 0; p < count; p++) {
            const double *cp = set->control + (size_t)(first + p) * 48;
            grid_direct(cp, nu, nv, method, positions + per * p);
            grid_exact_edges_n(cp, nu, nv, positions + per * p);
        }
    }
    return GEO_OK;
}

geo_status geo_patch_grid(const geo_patch_set *set, uint32_t patch, uint32_t nu, uint32_t nv, geo_eval_method method,
                          float *positions)
{
    if (patch >= set->patch_count)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "patch grid: patch %u of %u, %u x %u steps", patch,
                        set->patch_count, nu, nv);
    return geo_patch_grids(set, patch, 1, nu, nv, method, positions);
}

/* ---- curved PN triangles (§8.13) ------------------------------------------------------ */

geo_pn_options geo_pn_options_default(void)
{
    geo_pn_options o;
    memset(&o, 0, sizeof o);
    o.level = 4;
    return o;
}

enum { B300, B030, B003, B210, B120, B021, B012, B102, B201, B111 };
enum { N200, N020, N002, N110, N011, N101 };

/* Edge control point near corner a on edge a-b: the point a third of the way
 * along, projected onto a's tangent plane (Vlachos et al.: w_ij = (Pj - Pi) . Ni). */
static void pn_edge_point(const double a[3], const double na[3], const double b[3], double out[3])
{
    double w = (b[0] - a[0]) * na[0] + (b[1] - a[1]) * na[1] + (b[2] - a[2]) * na[2];
    for (int d = 0; d < 3; d++)
        out[d] = (2.0 * a[d] + b[d] - w * na[d]) / 3.0;
}

/* Mid-edge normal coefficient: the average of the end normals reflected in
 * the plane perpendicular to the edge, v_ij = 2 (Pj - Pi).(Ni + Nj) / |Pj - Pi|^2. */
static void pn_edge_normal(const double a[3], const double na[3], const double b[3], const double nb[3],
                           double out[3])
{
    double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double len2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    double v = len2 > 0 ? 2.0 * (e[0] * (na[0] + nb[0]) + e[1] * (na[1] + nb[1]) + e[2] * (na[2] + nb[2])) / len2 : 0.0;
    double n[3], l = 0;
    for (int d = 0; d < 3; d++) {
        n[d] = na[d] + nb[d] - v * e[d];
        l += n[d] * n[d];
    }
    l = l > 0 ? 1.0 / sqrt(l) : 0.0;
    for (int d = 0; d < 3; d++)
        out[d] = n[d] * l;
}

static void normalize3(double n[3])
{
    double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (l > 0)
        for (int d = 0; d < 3; d++)
            n[d] /= l;
}

void geo_pn_control_points(const float p[9], const float n[9], geo_pn_triangle *t)
{
    double P[3][3], N[3][3];
    double (*b)[3] = t->b, (*nq)[3] = t->n;
    for (int k = 0; k < 3; k++)
        for (int d = 0; d < 3; d++) {
            P[k][d] = p[k * 3 + d];
            N[k][d] = n[k * 3 + d];
        }
    for (int k = 0; k < 3; k++)
        normalize3(N[k]);
    for (int d = 0; d < 3; d++) {
        b[B300][d] = P[0][d];
        b[B030][d] = P[1][d];
        b[B003][d] = P[2][d];
    }
    pn_edge_point(P[0], N[0], P[1], b[B210]);
    pn_edge_point(P[1], N[1], P[0], b[B120]);
    pn_edge_point(P[1], N[1], P[2], b[B021]);
    pn_edge_point(P[2], N[2], P[1], b[B012]);
    pn_edge_point(P[2], N[2], P[0], b[B102]);
    pn_edge_point(P[0], N[0], P[2], b[B201]);
    /* b111 = E + (E - V) / 2 (the paper); the book's ((V + E) / 2) is a
     * different, flatter centre that loses quadratic precision. */
    for (int d = 0; d < 3; d++) {
        double E = (b[B210][d] + b[B120][d] + b[B021][d] + b[B012][d] + b[B102][d] + b[B201][d]) / 6.0;
        double V = (P[0][d] + P[1][d] + P[2][d]) / 3.0;
        b[B111][d] = E + (E - V) / 2.0;
    }
    for (int d = 0; d < 3; d++) {
        nq[N200][d] = N[0][d];
        nq[N020][d] = N[1][d];
        nq[N002][d] = N[2][d];
    }
    pn_edge_normal(P[0], N[0], P[1], N[1], nq[N110]);
    pn_edge_normal(P[1], N[1], P[2], N[2], nq[N011]);
    pn_edge_normal(P[2], N[2], P[0], N[0], nq[N101]);
}

void geo_pn_evaluate(const geo_pn_triangle *t, double u, double v, double position[3], double normal[3])
{
    const double (*b)[3] = t->b, (*nq)[3] = t->n;
    double w = 1.0 - u - v;
    /* b(u,v) = sum over i+j+k=3 of b_ijk 3!/(i!j!k!) w^i u^j v^k; the book's
     * printed sum has b210 twice: the w^2 v term belongs to b201. */
    for (int d = 0; d < 3; d++) {
        position[d] = b[B300][d] * w * w * w + b[B030][d] * u * u * u + b[B003][d] * v * v * v +
                      b[B210][d] * 3 * w * w * u + b[B120][d] * 3 * w * u * u + b[B201][d] * 3 * w * w * v +
                      b[B021][d] * 3 * u * u * v + b[B102][d] * 3 * w * v * v + b[B012][d] * 3 * u * v * v +
                      b[B111][d] * 6 * w * u * v;
        if (normal)
            normal[d] = nq[N200][d] * w * w + nq[N020][d] * u * u + nq[N002][d] * v * v + nq[N110][d] * w * u +
                        nq[N011][d] * u * v + nq[N101][d] * w * v;
    }
    if (normal)
        normalize3(normal);
}

/* A PN triangle's rows v = const as polynomials in u (w = s - u,
 * s = 1 - v): collecting the paper's sum by powers of u, the coefficient of
 * u^k is a Bézier polynomial in v of degree 3 - k whose control points are
 * differences of the control net; c[k][i] is its i-th control point. The
 * normal field's rows likewise, one degree lower. */
typedef struct pn_rows {
    double c[4][4][3];
    int degree;
} pn_rows;

static void pn_rows_cubic(const geo_pn_triangle *tri, pn_rows *r)
{
    const double(*b)[3] = tri->b;
    r->degree = 3;
    for (int d = 0; d < 3; d++) {
        r->c[0][0][d] = b[B300][d];
        r->c[0][1][d] = b[B201][d];
        r->c[0][2][d] = b[B102][d];
        r->c[0][3][d] = b[B003][d];
        r->c[1][0][d] = 3 * (b[B210][d] - b[B300][d]);
        r->c[1][1][d] = 3 * (b[B111][d] - b[B201][d]);
        r->c[1][2][d] = 3 * (b[B012][d] - b[B102][d]);
        r->c[2][0][d] = 3 * (b[B300][d] - 2 * b[B210][d] + b[B120][d]);
        r->c[2][1][d] = 3 * (b[B201][d] - 2 * b[B111][d] + b[B021][d]);
        r->c[3][0][d] = b[B030][d] - b[B300][d] + 3 * (b[B210][d] - b[B120][d]);
    }
}

static void pn_rows_normal(const geo_pn_triangle *tri, bool linear, pn_rows *r)
{
    const double(*nq)[3] = tri->n;
    memset(r, 0, sizeof *r);
    r->degree = 2;
    for (int d = 0; d < 3; d++) {
        if (linear) {
            /* w N1 + u N2 + v N3 */
            r->c[0][0][d] = nq[N200][d];
            r->c[0][1][d] = 0.5 * (nq[N200][d] + nq[N002][d]);
            r->c[0][2][d] = nq[N002][d];
            r->c[1][0][d] = r->c[1][1][d] = nq[N020][d] - nq[N200][d];
            continue;
        }
        r->c[0][0][d] = nq[N200][d];
        r->c[0][1][d] = 0.5 * nq[N101][d];
        r->c[0][2][d] = nq[N002][d];
        r->c[1][0][d] = nq[N110][d] - 2 * nq[N200][d];
        r->c[1][1][d] = nq[N011][d] - nq[N101][d];
        r->c[2][0][d] = nq[N200][d] + nq[N020][d] - nq[N110][d];
    }
}

/* Scales `count` xyz vectors to unit length (zero stays zero). Four at a
 * time: the interleaved x0y0z0x1 y1z1x2y2 z2x3y3z3 is transposed by
 * shuffles to x, y, z vectors, so the lengths, square roots and divisions
 * are one vector operation each, then the factors are spread back. */
static void normalize_xyz(float *v, size_t count)
{
    size_t i = 0;
#if defined(__SSE2__)
    for (; i + 4 <= count; i += 4) {
        float *q = v + i * 3;
        __m128 v0 = _mm_loadu_ps(q), v1 = _mm_loadu_ps(q + 4), v2 = _mm_loadu_ps(q + 8);
        __m128 b = _mm_shuffle_ps(v1, v2, _MM_SHUFFLE(0, 1, 0, 2));                 /* x2 . x3 . */
        __m128 x = _mm_shuffle_ps(v0, b, _MM_SHUFFLE(2, 0, 3, 0));                  /* x0 x1 x2 x3 */
        __m128 ya = _mm_shuffle_ps(v0, v1, _MM_SHUFFLE(0, 0, 0, 1));                /* y0 . y1 . */
        __m128 yb = _mm_shuffle_ps(v1, v2, _MM_SHUFFLE(0, 2, 0, 3));                /* y2 . y3 . */
        __m128 y = _mm_shuffle_ps(ya, yb, _MM_SHUFFLE(2, 0, 2, 0));                 /* y0 y1 y2 y3 */
        __m128 za = _mm_shuffle_ps(v0, v1, _MM_SHUFFLE(0, 1, 0, 2));                /* z0 . z1 . */
        __m128 z = _mm_shuffle_ps(za, v2, _MM_SHUFFLE(3, 0, 2, 0));                 /* z0 z1 z2 z3 */
        __m128 len2 = _mm_add_ps(_mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y)), _mm_mul_ps(z, z));
        __m128 inv = _mm_div_ps(_mm_set1_ps(1.0f), _mm_sqrt_ps(len2));
        inv = _mm_and_ps(inv, _mm_cmpgt_ps(len2, _mm_setzero_ps()));
        _mm_storeu_ps(q, _mm_mul_ps(v0, _mm_shuffle_ps(inv, inv, _MM_SHUFFLE(1, 0, 0, 0))));
        _mm_storeu_ps(q + 4, _mm_mul_ps(v1, _mm_shuffle_ps(inv, inv, _MM_SHUFFLE(2, 2, 1, 1))));
        _mm_storeu_ps(q + 8, _mm_mul_ps(v2, _mm_shuffle_ps(inv, inv, _MM_SHUFFLE(3, 3, 3, 2))));
    }
#endif
    for (; i < count; i++) {
        float *q = v + i * 3;
        float l2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
        float inv = l2 > 0 ? 1.0f / sqrtf(l2) : 0.0f;
        q[0] *= inv;
        q[1] *= inv;
        q[2] *= inv;
    }
}

/* The rows' states down the rows. A row's state is its polynomial in u as
 * forward differences with step h from u = 0: f = a_0, Δ = a_1 h + a_2 h^2
 * + a_3 h^3, Δ² = 2 a_2 h^2 + 6 a_3 h^3, Δ³ = 6 a_3 h^3 (xyz each), and as
 * every a_k is a polynomial in v, so is each state component: its own
 * forward differences in v (t[r] = Δ^r in v, 12 doubles each) step it from
 * row to row (§8.14 in two directions). Double precision: these run over
 * all rows, at a few additions per row. */
static void pn_row_states(const pn_rows *rows, double h, double t[4][12])
{
    double h2 = h * h, h3 = h2 * h;
    const double(*c0)[3] = rows->c[0], (*c1)[3] = rows->c[1], (*c2)[3] = rows->c[2], (*c3)[3] = rows->c[3];
    bool cubic = rows->degree == 3;
    /* Straight-line per coordinate, the degree tested once: the per-triangle
     * setup is a third of a small triangle's cost. Only the lanes that
     * pn_row and pn_step_rows read are written. */
    for (int d = 0; d < 3; d++) {
        /* p_kj: coefficient of u^k v^j, from the Bézier controls in v (a
         * cubic field; the normals' quadratic one has zero top terms) */
        double p00 = c0[0][d], p01, p02, p03, p10 = c1[0][d], p11, p12, p20 = c2[0][d], p21, p30;
        if (cubic) {
            p01 = 3 * (c0[1][d] - c0[0][d]);
            p02 = 3 * (c0[2][d] - 2 * c0[1][d] + c0[0][d]);
            p03 = c0[3][d] - 3 * c0[2][d] + 3 * c0[1][d] - c0[0][d];
            p11 = 2 * (c1[1][d] - c1[0][d]);
            p12 = c1[2][d] - 2 * c1[1][d] + c1[0][d];
            p21 = c2[1][d] - c2[0][d];
            p30 = c3[0][d];
        } else {
            p01 = 2 * (c0[1][d] - c0[0][d]);
            p02 = c0[2][d] - 2 * c0[1][d] + c0[0][d];
            p03 = 0;
            p11 = c1[1][d] - c1[0][d];
            p12 = 0;
            p21 = 0;
            p30 = 0;
        }
        /* component m in powers of v (degree 3 - m), then its differences in v:
         * q0 + q1 v + q2 v^2 + q3 v^3 -> q0, ((q3 h + q2) h + q1) h, (6 q3 h + 2 q2) h^2, 6 q3 h^3 */
        t[0][d] = p00;
        t[1][d] = ((p03 * h + p02) * h + p01) * h;
        t[2][d] = (6 * p03 * h + 2 * p02) * h2;
        t[3][d] = 6 * p03 * h3;
        double e0 = h * p10 + h2 * p20 + h3 * p30, e1 = h * p11 + h2 * p21, e2 = h * p12;
        t[0][3 + d] = e0;
        t[1][3 + d] = (e2 * h + e1) * h;
        t[2][3 + d] = 2 * e2 * h2;
        double g0 = 2 * h2 * p20 + 6 * h3 * p30, g1 = 2 * h2 * p21;
        t[0][6 + d] = g0;
        t[1][6 + d] = g1 * h;
        t[0][9 + d] = 6 * h3 * p30;
    }
}

/* One row of `len` points from its position state (f, Δ, Δ², Δ³ in u,
 * xyz each) and, when nrm is given, its normal state (f, Δ, Δ²): f += Δ,
 * Δ += Δ², Δ² += Δ³ per point, in double, rounded to float on output.
 * `spill` allows four-float stores at the last point (whose fourth float
 * the next row overwrites). */
#if defined(__SSE2__)
/* Rows of at most PN_FLOAT_ROW points step in float, xyz in one register:
 * from a start rounded once, at most PN_FLOAT_ROW - 1 additions can drift
 * by a few float ulps of the triangle's size, like the final rounding of a
 * double row; the short rows are where the setup dominates. */
#define PN_FLOAT_ROW 9

static __m128 xyz_from_double(const double *v)
{
    return _mm_movelh_ps(_mm_cvtpd_ps(_mm_loadu_pd(v)), _mm_cvtpd_ps(_mm_load_sd(v + 2)));
}

static void pn_row_float(const double *sp, const double *sn, uint32_t len, bool spill, float *pos, float *nrm)
{
    __m128 f = xyz_from_double(sp), p = xyz_from_double(sp + 3), q = xyz_from_double(sp + 6),
           r = xyz_from_double(sp + 9);
    uint32_t full = spill ? len : len - 1, i = 0;
    if (nrm) {
        __m128 n = xyz_from_double(sn), m = xyz_from_double(sn + 3), k = xyz_from_double(sn + 6);
        for (; i < full; i++) {
            _mm_storeu_ps(pos + (size_t)i * 3, f);
            _mm_storeu_ps(nrm + (size_t)i * 3, n);
            f = _mm_add_ps(f, p);
            p = _mm_add_ps(p, q);
            q = _mm_add_ps(q, r);
            n = _mm_add_ps(n, m);
            m = _mm_add_ps(m, k);
        }
        if (i < len) {
            _mm_storel_pi((__m64 *)(void *)(nrm + (size_t)i * 3), n);
            _mm_store_ss(nrm + (size_t)i * 3 + 2, _mm_movehl_ps(n, n));
        }
    } else {
        for (; i < full; i++) {
            _mm_storeu_ps(pos + (size_t)i * 3, f);
            f = _mm_add_ps(f, p);
            p = _mm_add_ps(p, q);
            q = _mm_add_ps(q, r);
        }
    }
    if (i < len) {
        _mm_storel_pi((__m64 *)(void *)(pos + (size_t)i * 3), f);
        _mm_store_ss(pos + (size_t)i * 3 + 2, _mm_movehl_ps(f, f));
    }
}
#endif

static void pn_row(const double *sp, const double *sn, uint32_t len, bool spill, float *pos, float *nrm)
{
    uint32_t i = 0;
#if defined(__SSE2__)
    if (len <= PN_FLOAT_ROW) {
        pn_row_float(sp, sn, len, spill, pos, nrm);
        return;
    }
    __m128d fxy = _mm_loadu_pd(sp), fz = _mm_load_sd(sp + 2), pxy = _mm_loadu_pd(sp + 3), pz = _mm_load_sd(sp + 5),
            qxy = _mm_loadu_pd(sp + 6), qz = _mm_load_sd(sp + 8), rxy = _mm_loadu_pd(sp + 9), rz = _mm_load_sd(sp + 11);
    uint32_t full = spill ? len : len - 1;
    if (nrm) {
        __m128d nxy = _mm_loadu_pd(sn), nz = _mm_load_sd(sn + 2), mxy = _mm_loadu_pd(sn + 3), mz = _mm_load_sd(sn + 5),
                kxy = _mm_loadu_pd(sn + 6), kz = _mm_load_sd(sn + 8);
        for (; i < full; i++) {
            _mm_storeu_ps(pos + (size_t)i * 3, _mm_movelh_ps(_mm_cvtpd_ps(fxy), _mm_cvtpd_ps(fz)));
            _mm_storeu_ps(nrm + (size_t)i * 3, _mm_movelh_ps(_mm_cvtpd_ps(nxy), _mm_cvtpd_ps(nz)));
            fxy = _mm_add_pd(fxy, pxy);
            fz = _mm_add_pd(fz, pz);
            pxy = _mm_add_pd(pxy, qxy);
            pz = _mm_add_pd(pz, qz);
            qxy = _mm_add_pd(qxy, rxy);
            qz = _mm_add_pd(qz, rz);
            nxy = _mm_add_pd(nxy, mxy);
            nz = _mm_add_pd(nz, mz);
            mxy = _mm_add_pd(mxy, kxy);
            mz = _mm_add_pd(mz, kz);
        }
        if (i < len) {
            double f[4];
            _mm_storeu_pd(f, nxy);
            _mm_storeu_pd(f + 2, nz);
            for (int d = 0; d < 3; d++)
                nrm[(size_t)i * 3 + d] = (float)f[d];
        }
    } else {
        for (; i < full; i++) {
            _mm_storeu_ps(pos + (size_t)i * 3, _mm_movelh_ps(_mm_cvtpd_ps(fxy), _mm_cvtpd_ps(fz)));
            fxy = _mm_add_pd(fxy, pxy);
            fz = _mm_add_pd(fz, pz);
            pxy = _mm_add_pd(pxy, qxy);
            pz = _mm_add_pd(pz, qz);
            qxy = _mm_add_pd(qxy, rxy);
            qz = _mm_add_pd(qz, rz);
        }
    }
    if (i < len) {
        double f[4];
        _mm_storeu_pd(f, fxy);
        _mm_storeu_pd(f + 2, fz);
        for (int d = 0; d < 3; d++)
            pos[(size_t)i * 3 + d] = (float)f[d];
    }
#else
    double f[3], p[3], q[3], r[3], n[3], m[3], k[3];
    for (int d = 0; d < 3; d++) {
        f[d] = sp[d];
        p[d] = sp[3 + d];
        q[d] = sp[6 + d];
        r[d] = sp[9 + d];
        n[d] = nrm ? sn[d] : 0;
        m[d] = nrm ? sn[3 + d] : 0;
        k[d] = nrm ? sn[6 + d] : 0;
    }
    (void)spill;
    for (; i < len; i++)
        for (int d = 0; d < 3; d++) {
            pos[(size_t)i * 3 + d] = (float)f[d];
            f[d] += p[d];
            p[d] += q[d];
            q[d] += r[d];
            if (nrm) {
                nrm[(size_t)i * 3 + d] = (float)n[d];
                n[d] += m[d];
                m[d] += k[d];
            }
        }
#endif
}

/* The next row's state: t[0] += t[1], t[1] += t[2], ... Row state
 * component m (f, Δ, Δ², Δ³ in u) has degree `degree` - m in v, so its
 * differences above that order are zero and are not added. */
static void add_lanes(double *a, const double *b, int n)
{
    int l = 0;
#if defined(__SSE2__)
    for (; l + 2 <= n; l += 2)
        _mm_storeu_pd(a + l, _mm_add_pd(_mm_loadu_pd(a + l), _mm_loadu_pd(b + l)));
#endif
    for (; l < n; l++)
        a[l] += b[l];
}

static void pn_step_rows(double t[4][12], int degree)
{
    if (degree == 3) {
        add_lanes(t[0], t[1], 9);
        add_lanes(t[1], t[2], 6);
        add_lanes(t[2], t[3], 3);
    } else {
        add_lanes(t[0], t[1], 6);
        add_lanes(t[1], t[2], 3);
    }
}

/* The grid row by row, each row by forward differencing in u from a state
 * that is itself forward-differenced down the rows (§8.14 in two
 * directions), so a row costs a dozen additions to set up. */
static void pn_grid_impl(const geo_pn_triangle *tri, uint32_t level, float *pos, float *nrm, bool linear_normals)
{
    double h = 1.0 / level, tp[4][12], tn[4][12];
    pn_rows rows;
    pn_rows_cubic(tri, &rows);
    pn_row_states(&rows, h, tp);
    if (nrm) {
        pn_rows_normal(tri, linear_normals, &rows);
        pn_row_states(&rows, h, tn);
    }
    size_t start = 0;
    for (uint32_t j = 0; j <= level; j++) {
        uint32_t len = level - j + 1;
        bool spill = j < level;
        pn_row(tp[0], tn[0], len, spill, pos + start * 3, nrm ? nrm + start * 3 : NULL);
        pn_step_rows(tp, 3);
        if (nrm)
            pn_step_rows(tn, 2);
        start += len;
    }
    if (nrm)
        normalize_xyz(nrm, start);
}

void geo_pn_grid(const geo_pn_triangle *t, uint32_t level, float *positions, float *normals)
{
    if (level == 0)
        return;
    pn_grid_impl(t, level, positions, normals, false);
}

/* Edge e of a PN triangle evaluated in its canonical orientation (the
 * endpoint with the smaller (position, normal) first) at t = k / level, so
 * both triangles sharing it produce the same bits. Writes positions and
 * normals of the level + 1 points in the triangle's own edge direction. */
static void pn_canonical_edge(const float pa[3], const float na[3], const float pb[3], const float nb[3],
                              uint32_t level, bool linear_normals, float *pos_out, float *nrm_out, size_t stride_pts,
                              bool reverse_out)
{
    bool swap = false;
    for (int d = 0; d < 6; d++) {
        float x = d < 3 ? pa[d] : na[d - 3], y = d < 3 ? pb[d] : nb[d - 3];
        if (x != y) {
            swap = y < x;
            break;
        }
    }
    const float *p0 = swap ? pb : pa, *n0 = swap ? nb : na, *p1 = swap ? pa : pb, *n1 = swap ? na : nb;
    double A[3], B[3], NA[3], NB[3], c[12], nm[3];
    for (int d = 0; d < 3; d++) {
        A[d] = p0[d];
        B[d] = p1[d];
        NA[d] = n0[d];
        NB[d] = n1[d];
    }
    normalize3(NA);
    normalize3(NB);
    memcpy(c, A, sizeof A);
    pn_edge_point(A, NA, B, c + 3);
    pn_edge_point(B, NB, A, c + 6);
    memcpy(c + 9, B, sizeof B);
    pn_edge_normal(A, NA, B, NB, nm);
    for (uint32_t k = 0; k <= level; k++) {
        double t = (double)k / level, p[3], n[3], s = 1.0 - t;
        geo_bezier_eval_cubic(c, t, p);
        for (int d = 0; d < 3; d++)
            n[d] = linear_normals ? s * NA[d] + t * NB[d] : NA[d] * s * s + NB[d] * t * t + nm[d] * s * t;
        normalize3(n);
        uint32_t idx = swap ? level - k : k;
        if (reverse_out)
            idx = level - idx;
        float *po = pos_out + (size_t)idx * stride_pts * 3;
        for (int d = 0; d < 3; d++) {
            po[d] = (float)p[d];
            if (nrm_out)
                nrm_out[(size_t)idx * stride_pts * 3 + d] = (float)n[d];
        }
        canonical_zero(po);
    }
}

static geo_status pn_prepare(const geo_mesh *in, geo_mesh **work)
{
    geo_status s = geo_mesh_copy(in, work);
    if (s)
        return s;
    geo_mesh *m = *work;
    if (!geo_mesh_is_triangles(m))
        s = geo_mesh_triangulate_fan(m);
    if (!s && !m->normals) {
        geo_normal_options no = geo_normal_options_default();
        no.weight = GEO_NORMAL_WEIGHT_ANGLE;
        s = geo_mesh_compute_normals(m, &no);
    }
    if (s) {
        geo_mesh_destroy(m);
        *work = NULL;
    }
    return s;
}

geo_status geo_pn_tessellate(const geo_mesh *mesh, const geo_pn_options *options, geo_mesh **out, geo_pn_stats *stats)
{
    *out = NULL;
    geo_pn_options o = options ? *options : geo_pn_options_default();
    if (o.level == 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "pn: level must be at least 1");
    uint64_t limit = o.max_vertices ? o.max_vertices : DEFAULT_MAX_VERTICES;
    if (limit > UINT32_MAX)
        limit = UINT32_MAX;
    geo_status s = geo_mesh_check(mesh);
    if (s)
        return s;
    uint64_t tris = geo_mesh_triangle_count(mesh);
    if (tris == 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "pn: the mesh has no faces");
    uint64_t per = ((uint64_t)o.level + 1) * ((uint64_t)o.level + 2) / 2;
    if (o.level > (1u << 20) || tris * per > limit)
        return geo_fail(GEO_ERR_LIMIT, "pn: level %u gives %llu vertices for %llu triangles (limit %llu); use a lower level",
                        o.level, (unsigned long long)(o.level > (1u << 20) ? UINT64_MAX : tris * per),
                        (unsigned long long)tris, (unsigned long long)limit);
    geo_mesh *work;
    s = pn_prepare(mesh, &work);
    if (s)
        return s;
    geo_pn_stats st;
    memset(&st, 0, sizeof st);
    st.triangles_in = work->face_count;
    bool normals = !o.no_normals;
    mesh_builder b;
    memset(&b, 0, sizeof b);
    uint64_t total = (uint64_t)work->face_count * per;
    uint64_t small = (uint64_t)work->face_count * o.level * o.level;
    float *pos = malloc((size_t)per * 3 * sizeof(float));
    float *nrm = malloc((size_t)per * 3 * sizeof(float));
    float *edge_pos = malloc(((size_t)o.level + 1) * 3 * sizeof(float));
    float *edge_nrm = malloc(((size_t)o.level + 1) * 3 * sizeof(float));
    if (!pos || !nrm || !edge_pos || !edge_nrm)
        s = geo_fail_oom();
    if (!s)
        s = builder_init(&b, total, small, small * 3, normals, false, per, true,
                         (uint64_t)work->face_count * 3 * o.level);
    double t0 = cpu_seconds();
    uint32_t L = o.level;
    for (uint32_t f = 0; f < work->face_count && !s; f++) {
        const uint32_t *c = geo_mesh_face(work, f);
        float P[3][3], N[3][3], pf[9], nf[9];
        for (int k = 0; k < 3; k++) {
            memcpy(P[k], work->positions + (size_t)c[k] * 3, sizeof P[k]);
            memcpy(N[k], work->normals + (size_t)c[k] * 3, sizeof N[k]);
            memcpy(pf + k * 3, P[k], sizeof P[k]);
            memcpy(nf + k * 3, N[k], sizeof N[k]);
        }
        geo_pn_triangle tri;
        geo_pn_control_points(pf, nf, &tri);
        pn_grid_impl(&tri, L, pos, nrm, o.linear_normals);
        /* Border from the shared edges: P1->P2 is row 0; P2->P3 is the last
         * point of each row; P3->P1 is the first point of each row, so they
         * are written point by point through the row starts. */
        for (int e = 0; e < 3; e++) {
            int a = e, bidx = (e + 1) % 3;
            pn_canonical_edge(P[a], N[a], P[bidx], N[bidx], L, o.linear_normals, edge_pos, edge_nrm, 1, false);
            for (uint32_t k = 0; k <= L; k++) {
                size_t g;
                if (e == 0)
                    g = k; /* row 0, i = k */
                else if (e == 1) {
                    uint32_t j = k; /* from P2 (i=L, j=0) to P3 (i=0, j=L) */
                    g = (size_t)j * (L + 1) - (j ? (size_t)j * (j - 1) / 2 : 0) + (L - j);
                } else {
                    uint32_t j = L - k; /* from P3 (j=L) to P1 (j=0), i = 0 */
                    g = (size_t)j * (L + 1) - (j ? (size_t)j * (j - 1) / 2 : 0);
                }
                memcpy(pos + g * 3, edge_pos + (size_t)k * 3, 12);
                memcpy(nrm + g * 3, edge_nrm + (size_t)k * 3, 12);
            }
        }
        st.points_evaluated += per;
        size_t g = 0;
        for (uint32_t j = 0; j <= L && !s; j++)
            for (uint32_t i = 0; i + j <= L && !s; i++, g++) {
                bool border = j == 0 || i == 0 || i + j == L;
                emit_vertex(&b, pos + g * 3, normals ? nrm + g * 3 : NULL, NULL, border, &b.map[g]);
            }
        for (uint32_t j = 0; j < L && !s; j++) {
            size_t r0 = (size_t)j * (L + 1) - (j ? (size_t)j * (j - 1) / 2 : 0);
            size_t r1 = r0 + (L - j + 1);
            for (uint32_t i = 0; i + j < L && !s; i++) {
                uint32_t up[3] = {b.map[r0 + i], b.map[r0 + i + 1], b.map[r1 + i]};
                add_cell(&b, up, 3, false);
                if (i + j + 1 < L) {
                    uint32_t down[3] = {b.map[r0 + i + 1], b.map[r1 + i + 1], b.map[r1 + i]};
                    add_cell(&b, down, 3, false);
                }
            }
        }
    }
    geo_mesh *result = NULL;
    if (!s)
        s = builder_finish(&b, &result);
    st.seconds = cpu_seconds() - t0;
    free(pos);
    free(nrm);
    free(edge_pos);
    free(edge_nrm);
    builder_free(&b);
    geo_mesh_destroy(work);
    if (s)
        return s;
    st.vertices = result->vertex_count;
    st.faces = result->face_count;
    if (stats)
        *stats = st;
    *out = result;
    return GEO_OK;
}
