/* The progressive-mesh text `geo simplify --progressive` writes and
 * geo-view reads: "geopm 1", "vertices N base B triangles T", then per
 * vertex "v x y z collapse_to" and per triangle "f a b c level" (0-based).
 * The reader validates what extraction relies on (collapse targets below
 * their vertex, triangle levels ascending, indices in range); its errors
 * name file:line. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal/error.h"
#include "internal/float_text.h"
#include "internal/growable.h"
#include "internal/int_text.h"
#include "internal/output.h"
#include "lod/lod_state.h"

/* Every record line takes at least this many bytes ("v 0 0 0 0\n"): larger counts are corrupt. */
#define PM_MIN_RECORD_BYTES 10
/* The file is read in chunks of this many bytes. */
#define PM_READ_CHUNK 65536

geo_status geo_pm_write(const geo_progressive_mesh *pm, const char *path)
{
    geo_output out;
    geo_status st = geo_output_open(&out, path, pm->mesh->allocator);
    if (st)
        return st;
    const geo_mesh *m = pm->mesh;
    fprintf(out.file, "geopm 1\nvertices %u base %u triangles %u\n", m->vertex_count, pm->base_vertices,
            m->face_count);
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        char x[3][GEO_FLOAT_TEXT_MAX];
        for (int k = 0; k < 3; k++)
            geo_format_float(x[k], m->positions[v * 3 + k]);
        fprintf(out.file, "v %s %s %s %u\n", x[0], x[1], x[2], pm->collapse_to[v]);
    }
    for (uint32_t t = 0; t < m->face_count; t++)
        fprintf(out.file, "f %u %u %u %u\n", m->indices[t * 3], m->indices[t * 3 + 1], m->indices[t * 3 + 2],
                pm->face_level[t]);
    return geo_output_commit(&out);
}

/* What parse fills in, handed to geo_lod_pm_assemble once complete. */
typedef struct pm_parts_read {
    geo_mesh *mesh;
    uint32_t *collapse_to, *face_level; /* sized for `vertices` and `triangles` */
    uint32_t base_vertices, vertices, triangles;
} pm_parts_read;

typedef struct cursor {
    const char *path;
    const geo_allocator *allocator;
    char *p, *end;
    unsigned line;
} cursor;

/* The next line, NUL-terminated in place; NULL at the end of the text. */
static char *next_line(cursor *c)
{
    if (c->p >= c->end)
        return NULL;
    char *start = c->p, *nl = memchr(start, '\n', (size_t)(c->end - start));
    if (nl) {
        *nl = 0;
        c->p = nl + 1;
    } else {
        c->p = c->end;
    }
    c->line++;
    return start;
}

static bool parse_u32(char **s, uint32_t *out)
{
    while (**s == ' ' || **s == '\t')
        (*s)++;
    if (**s < '0' || **s > '9')
        return false;
    const char *end = *s;
    uint64_t v = 0;
    if (geo_parse_uint64(*s, *s + strlen(*s), &v, &end) != GEO_INT_OK || v > UINT32_MAX)
        return false;
    *s = (char *)(uintptr_t)end;
    *out = (uint32_t)v;
    return true;
}

/* "vertices N base B triangles T": each keyword (blanks before it
 * optional, as in a scanf format) and a checked count after it, so a count
 * past 2^32 is an error rather than a value modulo 2^32. */
static bool parse_header_counts(char *s, uint32_t counts[3])
{
    static const char *const keywords[3] = {"vertices", "base", "triangles"};
    for (int i = 0; i < 3; i++) {
        while (*s == ' ' || *s == '\t')
            s++;
        size_t n = strlen(keywords[i]);
        if (strncmp(s, keywords[i], n) != 0)
            return false;
        s += n;
        if (!parse_u32(&s, &counts[i]))
            return false;
    }
    return true;
}

static bool parse_float(char **s, float *out)
{
    char *end;
    errno = 0;
    double v = strtod(*s, &end);
    if (end == *s || errno == ERANGE || !isfinite(v) || fabs(v) > 3.0e38)
        return false;
    *s = end;
    *out = (float)v;
    return true;
}

static bool at_line_end(const char *s)
{
    while (*s == ' ' || *s == '\t' || *s == '\r')
        s++;
    return *s == 0;
}

/* Parses the text into pm's parts (a mesh and its two arrays, which the
 * caller frees on failure). */
static geo_status parse(cursor *c, pm_parts_read *pm)
{
    char *s = next_line(c);
    if (!s || strncmp(s, "geopm 1", 7) != 0 || !at_line_end(s + 7))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:1: not a progressive mesh (no 'geopm 1' line)", c->path);
    uint32_t counts[3];
    s = next_line(c);
    if (!s || !parse_header_counts(s, counts))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: expected 'vertices N base B triangles T'", c->path, c->line);
    uint32_t vertices = counts[0], base = counts[1], triangles = counts[2];
    /* Every record line takes at least 10 bytes: counts beyond what the
     * file can hold are corrupt, and are refused before allocating. */
    size_t left = (size_t)(c->end - c->p);
    if ((uint64_t)vertices + triangles > left / PM_MIN_RECORD_BYTES + 1 || base > vertices || (vertices > 0 && base == 0) ||
        vertices >= UINT32_MAX / 3)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: counts (vertices %u, base %u, triangles %u) do not fit the file",
                        c->path, c->line, vertices, base, triangles);
    geo_status st = geo_mesh_create(c->allocator, &pm->mesh);
    if (!st)
        st = geo_mesh_reserve(pm->mesh, vertices, triangles, triangles * 3);
    if (!st && vertices)
        st = geo_mesh_add_vertices(pm->mesh, vertices, NULL);
    if (st)
        return st;
    pm->base_vertices = base;
    pm->vertices = vertices;
    pm->triangles = triangles;
    pm->collapse_to = geo_alloc(c->allocator, geo_lod_pm_array_bytes(vertices));
    pm->face_level = geo_alloc(c->allocator, geo_lod_pm_array_bytes(triangles));
    if (!pm->collapse_to || !pm->face_level)
        return geo_fail_oom();
    float *pos = pm->mesh->positions;
    for (uint32_t v = 0; v < vertices; v++) {
        s = next_line(c);
        if (!s)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: ends after %u of %u vertices", c->path, c->line, v,
                            vertices);
        if (s[0] != 'v' || (s[1] != ' ' && s[1] != '\t'))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: expected a 'v x y z collapse_to' line", c->path, c->line);
        s += 1;
        uint32_t to;
        if (!parse_float(&s, pos + 3 * (size_t)v) || !parse_float(&s, pos + 3 * (size_t)v + 1) ||
            !parse_float(&s, pos + 3 * (size_t)v + 2) || !parse_u32(&s, &to) || !at_line_end(s))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: malformed vertex (want three finite numbers and an index)",
                            c->path, c->line);
        /* Base vertices stay; every other vertex collapses onto an earlier one,
         * which is what makes extraction terminate. */
        if (v < base ? to != v : to >= v)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: vertex %u collapses to %u (must be %s)", c->path, c->line,
                            v, to, v < base ? "itself, a base vertex" : "an earlier vertex");
        pm->collapse_to[v] = to;
    }
    uint32_t previous_level = 0;
    for (uint32_t t = 0; t < triangles; t++) {
        s = next_line(c);
        if (!s)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: ends after %u of %u triangles", c->path, c->line, t,
                            triangles);
        if (s[0] != 'f' || (s[1] != ' ' && s[1] != '\t'))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: expected an 'f a b c level' line", c->path, c->line);
        s += 1;
        uint32_t tri[3], level;
        if (!parse_u32(&s, &tri[0]) || !parse_u32(&s, &tri[1]) || !parse_u32(&s, &tri[2]) ||
            !parse_u32(&s, &level) || !at_line_end(s))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: malformed triangle (want four indices)", c->path, c->line);
        for (int k = 0; k < 3; k++)
            if (tri[k] >= vertices)
                return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: vertex index %u out of range (%u vertices)", c->path,
                                c->line, tri[k], vertices);
        if (level < previous_level || level > vertices)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: triangle level %u out of order (levels ascend, <= %u)",
                            c->path, c->line, level, vertices);
        previous_level = level;
        pm->face_level[t] = level;
        if ((st = geo_mesh_add_face(pm->mesh, tri, 3)))
            return st;
    }
    while ((s = next_line(c)))
        if (!at_line_end(s))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: text after the last triangle", c->path, c->line);
    return GEO_OK;
}

/* The whole file, NUL-terminated, from the allocator (*capacity bytes). */
static geo_status read_text(const char *path, const geo_allocator *a, char **out, size_t *size, size_t *capacity)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return geo_fail(GEO_ERR_IO, "%s: %s", path, strerror(errno));
    char *text = NULL;
    size_t n_total = 0, cap = 0;
    for (;;) {
        if (!geo_grow(a, (void **)&text, &cap, n_total + PM_READ_CHUNK + 1, 1, PM_READ_CHUNK * 4)) {
            geo_free(a, text, cap);
            fclose(f);
            return geo_fail_oom();
        }
        size_t n = fread(text + n_total, 1, PM_READ_CHUNK, f);
        n_total += n;
        if (n < PM_READ_CHUNK)
            break;
    }
    bool failed = ferror(f) != 0;
    fclose(f);
    if (failed) {
        geo_free(a, text, cap);
        return geo_fail(GEO_ERR_IO, "%s: read error", path);
    }
    text[n_total] = 0;
    *out = text;
    *size = n_total;
    *capacity = cap;
    return GEO_OK;
}

geo_status geo_pm_read(const char *path, const geo_allocator *allocator, geo_progressive_mesh **out)
{
    *out = NULL;
    char *text = NULL;
    size_t size = 0, capacity = 0;
    geo_status st = read_text(path, allocator, &text, &size, &capacity);
    if (st)
        return st;
    pm_parts_read pm = {0};
    cursor c = {path, allocator, text, text + size, 0};
    st = parse(&c, &pm);
    geo_free(allocator, text, capacity);
    if (!st)
        return geo_lod_pm_assemble(pm.mesh, pm.collapse_to, pm.face_level, pm.base_vertices, out);
    if (pm.mesh) {
        geo_free(allocator, pm.collapse_to, geo_lod_pm_array_bytes(pm.vertices));
        geo_free(allocator, pm.face_level, geo_lod_pm_array_bytes(pm.triangles));
        geo_mesh_destroy(pm.mesh);
    }
    return st;
}
