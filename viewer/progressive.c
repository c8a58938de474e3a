#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/core.h"
#include "progressive.h"

bool geo_view_is_progressive(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return false;
    char head[6] = "";
    size_t n = fread(head, 1, 5, f);
    fclose(f);
    return n == 5 && memcmp(head, "geopm", 5) == 0;
}

typedef struct cursor {
    const char *path;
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
    char *end;
    errno = 0;
    unsigned long long v = strtoull(*s, &end, 10);
    if (errno || v > UINT32_MAX)
        return false;
    *s = end;
    *out = (uint32_t)v;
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

static geo_status parse(cursor *c, geo_progressive_mesh *pm)
{
    char *s = next_line(c);
    if (!s || strncmp(s, "geopm 1", 7) != 0 || !at_line_end(s + 7))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:1: not a progressive mesh (no 'geopm 1' line)", c->path);
    uint32_t vertices, base, triangles;
    s = next_line(c);
    if (!s || sscanf(s, "vertices %u base %u triangles %u", &vertices, &base, &triangles) != 3)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: expected 'vertices N base B triangles T'", c->path, c->line);
    /* Every record line takes at least 10 bytes: counts beyond what the
     * file can hold are corrupt, and are refused before allocating. */
    size_t left = (size_t)(c->end - c->p);
    if ((uint64_t)vertices + triangles > left / 10 + 1 || base > vertices || (vertices > 0 && base == 0) ||
        vertices >= UINT32_MAX / 3)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%u: counts (vertices %u, base %u, triangles %u) do not fit the file",
                        c->path, c->line, vertices, base, triangles);
    geo_status st = geo_mesh_create(NULL, &pm->mesh);
    if (!st)
        st = geo_mesh_reserve(pm->mesh, vertices, triangles, triangles * 3);
    if (!st && vertices)
        st = geo_mesh_add_vertices(pm->mesh, vertices, NULL);
    if (st)
        return st;
    pm->base_vertices = base;
    pm->collapse_to = malloc((size_t)vertices * sizeof *pm->collapse_to + 1);
    pm->face_level = malloc((size_t)triangles * sizeof *pm->face_level + 1);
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

geo_status geo_view_progressive_read(const char *path, geo_progressive_mesh **out)
{
    *out = NULL;
    FILE *f = fopen(path, "rb");
    if (!f)
        return geo_fail(GEO_ERR_IO, "%s: %s", path, strerror(errno));
    char *text = NULL;
    size_t size = 0, capacity = 0;
    for (;;) {
        if (size + 65536 + 1 > capacity) {
            size_t grown_capacity = capacity ? 2 * capacity : 65536 * 4;
            char *grown = realloc(text, grown_capacity);
            if (!grown) {
                free(text);
                fclose(f);
                return geo_fail_oom();
            }
            text = grown;
            capacity = grown_capacity;
        }
        size_t n = fread(text + size, 1, 65536, f);
        size += n;
        if (n < 65536)
            break;
    }
    bool failed = ferror(f) != 0;
    fclose(f);
    if (failed) {
        free(text);
        return geo_fail(GEO_ERR_IO, "%s: read error", path);
    }
    text[size] = 0;
    geo_progressive_mesh *pm = calloc(1, sizeof *pm);
    if (!pm) {
        free(text);
        return geo_fail_oom();
    }
    cursor c = {path, text, text + size, 0};
    geo_status st = parse(&c, pm);
    free(text);
    if (st) {
        geo_progressive_destroy(pm);
        return st;
    }
    *out = pm;
    return GEO_OK;
}
