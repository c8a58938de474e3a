/* The patch file formats (§8.12): .bpt (a count, then per patch a degree
 * line and 16 control points) and Newell's indexed teaset (a count, lines
 * of 16 1-based indices, a vertex count, the vertices), read into a patch
 * set; .bpt written back. */
#define _POSIX_C_SOURCE 200809L
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/patch.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/float_text.h"
#include "internal/format_io.h"
#include "internal/output.h"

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
    /* scratch through the allocator the set will use */
    size_t idx_bytes = (size_t)n * 16 * sizeof(uint32_t), line_bytes = (size_t)n * sizeof(uint32_t), vert_bytes = 0;
    uint32_t *idx = geo_alloc(allocator, idx_bytes);
    uint32_t *idx_line = geo_alloc(allocator, line_bytes);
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
        vert_bytes = (size_t)nv * 3 * sizeof(double);
        verts = geo_alloc(allocator, vert_bytes);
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
    geo_free(allocator, idx, idx_bytes);
    geo_free(allocator, idx_line, line_bytes);
    geo_free(allocator, verts, vert_bytes);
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
    size_t len, capacity;
    geo_status s = geo_read_whole_file(allocator, path, 2, &buf, &len, &capacity);
    if (!s)
        s = geo_patch_set_read_memory(buf, len, path, allocator, out);
    geo_free(allocator, buf, capacity);
    return s;
}

geo_status geo_patch_set_write_bpt(const char *path, const geo_patch_set *set)
{
    geo_output out;
    geo_status s = geo_output_open(&out, path, set->allocator);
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
