/* Wavefront OBJ reader and writer, and the MTL material library (book §8.2).
 *
 * Reading streams the file through a fixed-size buffer: only complete logical
 * lines (a trailing '\' joins the next physical line) are parsed, the partial
 * tail is carried to the front before the next fread, and the buffer grows
 * only for a line longer than itself. Every number and index is checked;
 * failures say "file:line: message".
 *
 * OBJ indexes positions, texture coordinates and normals separately, while a
 * GPU mesh has one index per vertex. As the book describes, each distinct
 * (v, vt, vn) triple becomes one vertex. Vertex v is made from position v
 * and the first triple seen with it, so the position (and colour) arrays are
 * the mesh's own and no position is copied; a later, different triple with
 * the same v becomes an extra vertex numbered after all positions. While
 * every corner has the same shape with vt and vn absent or equal to v (files
 * written per vertex, and all files without vt/vn), nothing is looked up at
 * all and the vt/vn arrays become the mesh's uvs/normals: vertices then map
 * 1:1 to positions and vertex_origin stays NULL. After that, a byte per
 * position tells whether vertex v has the usual triple; only exceptions
 * (seams, mostly) go into a hash table.
 */
#define _DEFAULT_SOURCE /* madvise, MADV_HUGEPAGE */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

#include "geo/io.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/float_text.h"
#include "internal/formats.h"
#include "internal/output.h"

#define NONE UINT32_MAX
#define READ_CHUNK ((size_t)1 << 18) /* stays in L2 between read() and parsing */

/* ---- shared text helpers ----------------------------------------------- */

static inline bool is_eol(char c) { return c == '\n' || c == '\r'; }
static inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }
static inline bool is_digit(char c) { return (unsigned char)(c - '0') < 10; }

/* Length of the line break at p (1 or 2 for CRLF); p points at '\r' or '\n'. */
static inline int eol_length(const char *p) { return (p[0] == '\r' && p[1] == '\n') ? 2 : 1; }

/* Skips blanks and '\'-newline continuations (counting the lines they join). */
static const char *skip_blanks_slow(const char *p, uint64_t *line)
{
    for (;;) {
        while (is_space(*p))
            p++;
        if (p[0] == '\\' && is_eol(p[1])) {
            p += 1 + eol_length(p + 1);
            ++*line;
            continue;
        }
        return p;
    }
}

static inline const char *skip_blanks(const char *p, uint64_t *line)
{
    while (*p == ' ' || *p == '\t')
        p++;
    if (*p == '\\' || is_space(*p))
        p = skip_blanks_slow(p, line);
    return p;
}

/* Skips to the end of the logical line (continuations included), not past it. */
static const char *skip_to_eol(const char *p, uint64_t *line)
{
    for (;;) {
        while (!is_eol(*p))
            p++;
        if (p[-1] == '\\') {
            p += eol_length(p);
            ++*line;
            continue;
        }
        return p;
    }
}

static inline bool ends_token(char c) { return is_space(c) || is_eol(c) || c == '\\'; }

/* A short printable copy of the token at p for messages. */
static const char *token_text(const char *p, char *buf, size_t size)
{
    size_t n = 0;
    while (n + 1 < size && !is_space(p[n]) && !is_eol(p[n]) && p[n] != '\0') {
        unsigned char c = (unsigned char)p[n];
        buf[n] = (c < 32 || c == 127) ? '?' : (char)c;
        n++;
    }
    buf[n] = '\0';
    return buf;
}

/* Copies the rest of the logical line (continuations become a space),
 * trimmed, into a growable text buffer; *p is left at the line break. */
typedef struct text_buffer {
    char *data;
    size_t size, capacity;
    const geo_allocator *allocator;
} text_buffer;

static geo_status read_rest(const char **pp, uint64_t *line, text_buffer *t)
{
    const char *p = skip_blanks(*pp, line);
    t->size = 0;
    for (;;) {
        const char *start = p;
        while (!is_eol(*p) && !(p[0] == '\\' && is_eol(p[1])))
            p++;
        size_t n = (size_t)(p - start);
        if (t->size + n + 2 > t->capacity) {
            size_t cap = t->capacity ? t->capacity : 64;
            while (cap < t->size + n + 2)
                cap *= 2;
            char *d = geo_realloc(t->allocator, t->data, t->capacity, cap);
            if (!d)
                return geo_fail_oom();
            t->data = d;
            t->capacity = cap;
        }
        memcpy(t->data + t->size, start, n);
        t->size += n;
        if (*p == '\\') {
            p += 1 + eol_length(p + 1);
            ++*line;
            t->data[t->size++] = ' ';
            continue;
        }
        break;
    }
    while (t->size > 0 && is_space(t->data[t->size - 1]))
        t->size--;
    t->data[t->size] = '\0';
    *pp = p;
    return GEO_OK;
}

static void add_warning(geo_read_stats *stats, const char *format, ...) GEO_PRINTF(2, 3);
static void add_warning(geo_read_stats *stats, const char *format, ...)
{
    if (stats->warning_count < GEO_MAX_WARNINGS) {
        va_list ap;
        va_start(ap, format);
        vsnprintf(stats->warnings[stats->warning_count], sizeof stats->warnings[0], format, ap);
        va_end(ap);
    }
    stats->warning_count++;
}

static char *dup_text(const geo_allocator *a, const char *s)
{
    size_t n = strlen(s) + 1;
    char *p = geo_alloc(a, n);
    if (p)
        memcpy(p, s, n);
    return p;
}

static void free_text(const geo_allocator *a, char *s)
{
    if (s)
        geo_free(a, s, strlen(s) + 1);
}

/* Parses floats up to the end of the line into vals (at most max);
 * returns the count or -1 after recording an error. */
static int parse_floats(const char **pp, const char *end, uint64_t *line, const char *name, float *vals, int max)
{
    const char *p = *pp;
    int n = 0;
    for (;;) {
        p = skip_blanks(p, line);
        if (is_eol(*p))
            break;
        const char *q;
        char tok[40];
        if (n == max) {
            geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: too many numbers (at most %d) at '%s'", name,
                     (unsigned long long)*line, max, token_text(p, tok, sizeof tok));
            return -1;
        }
        if (!geo_parse_float_inline(p, end, &vals[n], &q) || !ends_token(*q)) {
            const char *t = token_text(p, tok, sizeof tok);
            const char *s = t + (*t == '-' || *t == '+');
            bool nonfinite = (s[0] | 0x20) == 'n' || (s[0] | 0x20) == 'i';
            double wide;
            const char *wq;
            bool too_large = geo_parse_double(p, end, &wide, &wq) && ends_token(*wq);
            geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: %s '%s'", name, (unsigned long long)*line,
                     nonfinite ? "non-finite number" : too_large ? "number out of float range" : "malformed number",
                     t);
            return -1;
        }
        p = q;
        n++;
    }
    *pp = p;
    return n;
}

/* ---- MTL ---------------------------------------------------------------- */

static bool keyword_is(const char *kw, size_t n, const char *word)
{
    return strlen(word) == n && memcmp(kw, word, n) == 0;
}

/* Number of arguments each map_* option takes (-o/-s/-t take up to 3 numbers). */
static int map_option_arguments(const char *opt, size_t n, bool *variable)
{
    static const struct {
        const char *name;
        int count;
    } table[] = {{"-blendu", 1}, {"-blendv", 1}, {"-cc", 1}, {"-clamp", 1}, {"-mm", 2}, {"-texres", 1},
                 {"-bm", 1}, {"-boost", 1}, {"-imfchan", 1}, {"-type", 1}, {"-o", 3}, {"-s", 3}, {"-t", 3}};
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++)
        if (keyword_is(opt, n, table[i].name)) {
            *variable = table[i].count == 3;
            return table[i].count;
        }
    return -1;
}

/* The file name of a map_* statement: options skipped, the rest (which may
 * hold spaces) kept as written. */
static const char *map_file_name(const char *text)
{
    const char *p = text;
    for (;;) {
        while (is_space(*p))
            p++;
        if (*p != '-')
            return p;
        const char *o = p;
        while (*p && !is_space(*p))
            p++;
        bool variable = false;
        int count = map_option_arguments(o, (size_t)(p - o), &variable);
        if (count < 0)
            return o; /* not an option: a name starting with '-' */
        for (int i = 0; i < count; i++) {
            while (is_space(*p))
                p++;
            const char *a = p;
            if (!*a)
                return a;
            if (variable && i > 0) {
                float v;
                const char *q;
                if (!geo_parse_float(a, a + strlen(a), &v, &q) || !(is_space(*q) || !*q))
                    break;
            }
            while (*p && !is_space(*p))
                p++;
        }
    }
}

static geo_status set_map(const geo_allocator *a, char **field, const char *text)
{
    const char *file = map_file_name(text);
    char *copy = dup_text(a, file);
    if (!copy)
        return geo_fail_oom();
    free_text(a, *field);
    *field = copy;
    return GEO_OK;
}

static void free_material_strings(const geo_allocator *a, geo_material *m)
{
    free_text(a, m->name);
    free_text(a, m->map_ambient);
    free_text(a, m->map_diffuse);
    free_text(a, m->map_specular);
    free_text(a, m->map_shininess);
    free_text(a, m->map_opacity);
    free_text(a, m->map_bump);
}

static uint32_t find_material(const geo_mesh *mesh, const char *name)
{
    for (uint32_t i = 0; i < mesh->material_count; i++)
        if (strcmp(mesh->materials[i].name, name) == 0)
            return i;
    return NONE;
}

/* Stores the material being parsed into the mesh (replacing an earlier one of
 * the same name, as a later definition wins in renderers). */
static geo_status commit_material(geo_mesh *mesh, geo_material *m)
{
    uint32_t existing = find_material(mesh, m->name);
    geo_status s;
    if (existing != NONE) {
        geo_material *dst = &mesh->materials[existing];
        char *name = dst->name;
        dst->name = NULL;
        free_material_strings(mesh->allocator, dst);
        *dst = *m;
        free_text(mesh->allocator, dst->name);
        dst->name = name;
        s = GEO_OK;
    } else {
        s = geo_mesh_add_material(mesh, m, NULL);
        free_material_strings(mesh->allocator, m);
    }
    geo_material_init(m);
    return s;
}

static geo_status parse_color(const char **p, const char *end, uint64_t *line, const char *name, float rgb[3])
{
    const char *q = skip_blanks(*p, line);
    if (strncmp(q, "spectral", 8) == 0 || strncmp(q, "xyz", 3) == 0) {
        *p = skip_to_eol(q, line); /* rare CIE forms: keep the default colour */
        return GEO_OK;
    }
    float v[3];
    int n = parse_floats(p, end, line, name, v, 3);
    if (n < 0)
        return GEO_ERR_INVALID_DATA;
    if (n != 1 && n != 3)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: expected 1 or 3 colour components, got %d", name,
                        (unsigned long long)*line, n);
    for (int i = 0; i < 3; i++)
        rgb[i] = v[n == 3 ? i : 0];
    return GEO_OK;
}

static geo_status parse_scalar(const char **p, const char *end, uint64_t *line, const char *name, float *out)
{
    float v[1];
    int n = parse_floats(p, end, line, name, v, 1);
    if (n < 0)
        return GEO_ERR_INVALID_DATA;
    if (n != 1)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: expected a number", name, (unsigned long long)*line);
    *out = v[0];
    return GEO_OK;
}

static geo_status parse_mtl_text(const char *text, const char *end, const char *name, geo_mesh *mesh, geo_read_stats *stats)
{
    const geo_allocator *a = mesh->allocator;
    geo_material m;
    geo_material_init(&m);
    bool open = false;
    text_buffer t = {NULL, 0, 0, a};
    uint64_t line = 1, unknown = 0, unknown_line = 0;
    char unknown_kw[32] = "";
    geo_status s = GEO_OK;
    const char *p = text;
    if ((unsigned char)p[0] == 0xef && (unsigned char)p[1] == 0xbb && (unsigned char)p[2] == 0xbf)
        p += 3;
    while (*p && !s) {
        p = skip_blanks(p, &line);
        if (is_eol(*p)) {
            p += eol_length(p);
            line++;
            continue;
        }
        if (*p == '\0')
            break;
        if (*p == '#') {
            p = skip_to_eol(p, &line);
            continue;
        }
        const char *kw = p;
        while (!ends_token(*p) && *p)
            p++;
        size_t n = (size_t)(p - kw);
        float *rgb = NULL;
        char **map = NULL;
        if (keyword_is(kw, n, "newmtl")) {
            s = read_rest(&p, &line, &t);
            if (!s && open)
                s = commit_material(mesh, &m);
            if (!s) {
                m.name = dup_text(a, t.size ? t.data : "default");
                if (!m.name)
                    s = geo_fail_oom();
                open = true;
            }
        } else if (!open) {
            s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: '%.*s' before the first newmtl", name,
                         (unsigned long long)line, (int)(n < 32 ? n : 32), kw);
        } else if (keyword_is(kw, n, "Ka")) {
            rgb = m.ambient;
        } else if (keyword_is(kw, n, "Kd")) {
            rgb = m.diffuse;
        } else if (keyword_is(kw, n, "Ks")) {
            rgb = m.specular;
        } else if (keyword_is(kw, n, "Ke")) {
            rgb = m.emissive;
        } else if (keyword_is(kw, n, "Ns")) {
            s = parse_scalar(&p, end, &line, name, &m.shininess);
        } else if (keyword_is(kw, n, "d")) {
            const char *q = skip_blanks(p, &line);
            if (strncmp(q, "-halo", 5) == 0 && ends_token(q[5]))
                p = q + 5;
            s = parse_scalar(&p, end, &line, name, &m.opacity);
        } else if (keyword_is(kw, n, "Tr")) {
            float tr = 0;
            s = parse_scalar(&p, end, &line, name, &tr);
            m.opacity = 1.0f - tr;
        } else if (keyword_is(kw, n, "Ni")) {
            s = parse_scalar(&p, end, &line, name, &m.ior);
        } else if (keyword_is(kw, n, "illum")) {
            float v = 0;
            s = parse_scalar(&p, end, &line, name, &v);
            if (!s && (v != floorf(v) || v < 0 || v > 10))
                s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: illum must be an integer 0..10", name,
                             (unsigned long long)line);
            else if (!s)
                m.illum = (int)v;
        } else if (keyword_is(kw, n, "map_Ka")) {
            map = &m.map_ambient;
        } else if (keyword_is(kw, n, "map_Kd")) {
            map = &m.map_diffuse;
        } else if (keyword_is(kw, n, "map_Ks")) {
            map = &m.map_specular;
        } else if (keyword_is(kw, n, "map_Ns")) {
            map = &m.map_shininess;
        } else if (keyword_is(kw, n, "map_d")) {
            map = &m.map_opacity;
        } else if (keyword_is(kw, n, "map_bump") || keyword_is(kw, n, "bump") || keyword_is(kw, n, "map_Bump")) {
            map = &m.map_bump;
        } else if (keyword_is(kw, n, "Tf") || keyword_is(kw, n, "sharpness") || keyword_is(kw, n, "disp") ||
                   keyword_is(kw, n, "decal") || keyword_is(kw, n, "refl") || keyword_is(kw, n, "map_aat") ||
                   (n >= 2 && kw[0] == 'P') || keyword_is(kw, n, "aniso") || keyword_is(kw, n, "anisor") ||
                   keyword_is(kw, n, "norm") || keyword_is(kw, n, "map_Ke") || (n > 4 && memcmp(kw, "map_", 4) == 0)) {
            p = skip_to_eol(p, &line); /* known statements libgeo does not model */
        } else {
            if (!unknown++) {
                unknown_line = line;
                snprintf(unknown_kw, sizeof unknown_kw, "%.*s", (int)(n < 24 ? n : 24), kw);
            }
            p = skip_to_eol(p, &line);
        }
        if (!s && rgb)
            s = parse_color(&p, end, &line, name, rgb);
        if (!s && map) {
            s = read_rest(&p, &line, &t);
            if (!s && t.size)
                s = set_map(a, map, t.data);
        }
        if (!s) {
            p = skip_blanks(p, &line);
            if (*p && !is_eol(*p)) {
                char tok[40];
                s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: unexpected '%s'", name, (unsigned long long)line,
                             token_text(p, tok, sizeof tok));
            }
        }
    }
    if (!s && open)
        s = commit_material(mesh, &m);
    else
        free_material_strings(a, &m);
    geo_free(a, t.data, t.capacity);
    if (!s && unknown && stats)
        add_warning(stats, "%s:%llu: skipped %llu unknown statement(s), the first '%s'", name,
                    (unsigned long long)unknown_line, (unsigned long long)unknown, unknown_kw);
    return s;
}

geo_status geo_mtl_read_memory(const void *data, size_t size, const char *name, geo_mesh *mesh,
                               geo_read_stats *stats)
{
    if (!name)
        name = "<memory>";
    /* A private copy ending in "\n\0" lets the scanners stop on the
     * terminator instead of checking bounds. */
    const geo_allocator *a = mesh->allocator;
    char *text = geo_alloc(a, size + 3);
    if (!text)
        return geo_fail_oom();
    if (size)
        memcpy(text, data, size);
    if (memchr(text, '\0', size)) {
        geo_free(a, text, size + 3);
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: NUL byte in material library (UTF-16 is not supported)", name);
    }
    /* two line breaks: a final '\' continuation still ends in one */
    text[size] = '\n';
    text[size + 1] = '\n';
    text[size + 2] = '\0';
    geo_status s = parse_mtl_text(text, text + size + 2, name, mesh, stats);
    geo_free(a, text, size + 3);
    return s;
}

/* ---- OBJ reading -------------------------------------------------------- */

/* A welded triple other than a position's usual one (see obj_reader). */
typedef struct triple_entry {
    uint32_t v, t, n;
    uint32_t vertex; /* v itself, or EXTRA_BIT | extra number; NONE: empty slot */
} triple_entry;

#define UNSET (NONE - 1)
/* Corners naming an extra vertex carry its number with this bit until the
 * final vertex count is known. */
#define EXTRA_BIT (UINT32_C(1) << 31)

/* what vertex v stands for while welding */
enum { V_UNUSED = 0, V_USUAL = 1, V_OWN_TRIPLE = 2 };

typedef struct obj_reader {
    const char *name;
    const geo_read_options *options;
    geo_mesh *mesh;
    geo_read_stats *stats;
    const geo_allocator *alloc;
    uint64_t line;
    const char *end; /* of the lines being parsed */

    /* The file's elements, in file order. Vertex v is position v, so pos
     * and col become the mesh's arrays; so do tex and nrm when the usual
     * triple indexes them like v (patched where vertices differ). */
    float *pos; /* 3 per v */
    float *col; /* 4 per v (rgba), NULL until a v has colours */
    float *tex; /* 2 per vt */
    float *nrm; /* 3 per vn */
    uint32_t pos_count, tex_count, nrm_count;
    size_t pos_cap, tex_cap, nrm_cap;

    /* Direct mode: every corner so far had the same shape, vt absent or
     * equal to v, vn absent or equal to v: vertex = v, nothing to weld. */
    bool direct, shape_known, shape_uv, shape_normal;
    /* Welding (§8.2): vertex v keeps the first triple seen with v; other
     * triples with that v become extra vertices, numbered after all
     * positions. Most files index vt and vn like v nearly everywhere (seams
     * are the exception), so a position's "usual" triple is the shape above
     * with v: state[v] says whether vertex v has it (V_USUAL), has another
     * triple of its own (V_OWN_TRIPLE, kept in the table) or is unused. Only
     * the exceptions and extra vertices go into an open-addressing table, so
     * the per-corner check is one byte, and at the end the file's vt/vn
     * arrays become the mesh's, patched where vertices differ. */
    uint8_t *state; /* per v */
    triple_entry *table;
    size_t table_count, table_cap; /* power of two */
    triple_entry *extra;           /* extra vertices in order */
    /* When many positions have triples of their own (vt/vn numbered apart
     * from v, as many exporters do), those move from the table into a
     * per-position array: one direct load per corner instead of a hash. */
    uint32_t (*own)[2];            /* per v: t, n of vertex v's own triple; NULL until needed */
    size_t own_in_table;
    size_t extra_count, extra_cap;
    bool any_uv, any_normal; /* some triple names a vt / vn */
    const uint32_t *pending; /* corners of the statement being read, not yet in the mesh */
    size_t pending_count;

    size_t face_cap, index_cap; /* mesh face_offsets (cap + 1), face arrays (cap), indices */
    uint32_t material;
    uint32_t smoothing;
    char *material_name; /* of the current usemtl, to skip repeats */

    uint64_t unknown, unknown_line;
    char unknown_kw[32];
    bool warned_undefined_material;
    text_buffer text;
} obj_reader;

static geo_status fail_at(const obj_reader *r, const char *format, ...) GEO_PRINTF(2, 3);
static geo_status fail_at(const obj_reader *r, const char *format, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, format);
    vsnprintf(msg, sizeof msg, format, ap);
    va_end(ap);
    return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: %s", r->name, (unsigned long long)r->line, msg);
}

/* Large arrays are asked to use transparent huge pages where the C library
 * owns them: first-touch page faults are a large share of reading time. The
 * whole pages around the block are advised, so the block's mapping stays one
 * region and realloc can still grow it by remapping instead of copying. */
static void advise_huge(const geo_allocator *a, void *p, size_t bytes)
{
#if defined(MADV_HUGEPAGE)
    if (a || bytes < ((size_t)2 << 20))
        return;
    uintptr_t start = (uintptr_t)p & ~(uintptr_t)4095;
    uintptr_t stop = ((uintptr_t)p + bytes + 4095) & ~(uintptr_t)4095;
    madvise((void *)start, stop - start, MADV_HUGEPAGE);
#else
    (void)a;
    (void)p;
    (void)bytes;
#endif
}

/* Grows a buffer of `elem`-byte elements to hold `need`, doubling. */
static bool grow_array(const geo_allocator *a, void **array, size_t *cap, size_t need, size_t elem)
{
    if (need <= *cap && *array)
        return true;
    size_t c = *cap ? *cap : 1024;
    while (c < need)
        c *= 2;
    void *p = geo_realloc(a, *array, *cap * elem, c * elem);
    if (!p)
        return false;
    advise_huge(a, p, c * elem);
    *array = p;
    *cap = c;
    return true;
}

/* Resizes an array that shares its capacity `old` -> `cap` with others;
 * NULL arrays stay NULL. */
static bool resize(const geo_allocator *a, void **array, size_t old, size_t cap, size_t elem)
{
    if (!*array)
        return true;
    void *p = geo_realloc(a, *array, old * elem, cap * elem);
    if (!p)
        return false;
    advise_huge(a, p, cap * elem);
    *array = p;
    return true;
}

static float *zeroed_floats(const geo_allocator *a, size_t count)
{
    float *p;
    if (a) {
        p = geo_alloc(a, count * 4);
        if (p)
            memset(p, 0, count * 4);
    } else {
        p = calloc(count ? count : 1, 4); /* fresh zero pages cost nothing until written */
    }
    return p;
}

static geo_status add_position(obj_reader *r, const float *v, int n)
{
    if (r->pos_count == (r->direct ? UNSET : EXTRA_BIT))
        return fail_at(r, "too many vertices (the limit is %u%s)", r->direct ? UNSET : EXTRA_BIT,
                       r->direct ? "" : " when vt/vn indices differ from v");
    if (r->pos_count == r->pos_cap) {
        size_t old = r->pos_cap, cap = old ? old * 2 : 4096;
        if (cap > NONE)
            cap = NONE;
        const geo_allocator *a = r->alloc;
        if (!r->pos && !(r->pos = geo_alloc(a, cap * 12)))
            return geo_fail_oom();
        if (!resize(a, (void **)&r->pos, old, cap, 12) || !resize(a, (void **)&r->col, old, cap, 16))
            return geo_fail_oom();
        if (r->state) {
            uint8_t *st = geo_realloc(a, r->state, old, cap);
            if (!st)
                return geo_fail_oom();
            r->state = st;
        }
        if (r->own) {
            uint32_t(*own)[2] = geo_realloc(a, r->own, old * sizeof *own, cap * sizeof *own);
            if (!own)
                return geo_fail_oom();
            r->own = own;
        }
        r->pos_cap = cap;
    }
    size_t i = r->pos_count;
    memcpy(r->pos + i * 3, v, 12);
    if (n == 6 && !r->col) {
        r->col = geo_alloc(r->alloc, r->pos_cap * 16);
        if (!r->col)
            return geo_fail_oom();
        for (size_t k = 0; k < i * 4; k++)
            r->col[k] = 1.0f;
    }
    if (r->col) {
        float *c = r->col + i * 4;
        if (n == 6) {
            c[0] = v[3];
            c[1] = v[4];
            c[2] = v[5];
        } else {
            c[0] = c[1] = c[2] = 1.0f;
        }
        c[3] = 1.0f;
    }
    if (r->state)
        r->state[i] = V_UNUSED;
    r->pos_count++;
    return GEO_OK;
}

/* Leaves direct mode: every v a corner named so far has its usual triple. */
static geo_status start_welding(obj_reader *r)
{
    geo_mesh *m = r->mesh;
    if (r->pos_count > EXTRA_BIT)
        return fail_at(r, "too many vertices (the limit is %u when vt/vn indices differ from v)", EXTRA_BIT);
    r->direct = false;
    r->any_uv = r->shape_uv;
    r->any_normal = r->shape_normal;
    r->state = r->alloc ? geo_alloc(r->alloc, r->pos_cap) : calloc(r->pos_cap ? r->pos_cap : 1, 1);
    if (!r->state)
        return geo_fail_oom();
    if (r->alloc)
        memset(r->state, 0, r->pos_cap);
    r->table = geo_alloc(r->alloc, 1024 * sizeof *r->table);
    if (!r->table)
        return geo_fail_oom();
    r->table_cap = 1024;
    for (size_t i = 0; i < r->table_cap; i++)
        r->table[i].vertex = NONE;
    const uint32_t *lists[4] = {m->indices, m->line_indices, m->point_indices, r->pending};
    uint64_t counts[4] = {m->face_offsets[m->face_count], m->line_count ? m->line_offsets[m->line_count] : 0,
                          m->point_count, r->pending_count};
    for (int l = 0; l < 4; l++)
        for (uint64_t i = 0; i < counts[l]; i++)
            r->state[lists[l][i]] = V_USUAL;
    return GEO_OK;
}

static inline size_t triple_hash(uint32_t v, uint32_t t, uint32_t n)
{
    uint64_t h = ((uint64_t)v * 0x9e3779b97f4a7c15u) ^ ((uint64_t)t * 0xc2b2ae3d27d4eb4fu) ^
                 ((uint64_t)n * 0x165667b19e3779f9u);
    return (size_t)(h ^ (h >> 29));
}

static uint32_t table_find(const obj_reader *r, uint32_t v, uint32_t t, uint32_t n)
{
    size_t mask = r->table_cap - 1;
    for (size_t i = triple_hash(v, t, n) & mask;; i = (i + 1) & mask) {
        const triple_entry *e = &r->table[i];
        if (e->vertex == NONE)
            return NONE;
        if (e->v == v && e->t == t && e->n == n)
            return e->vertex;
    }
}

static geo_status table_insert(obj_reader *r, uint32_t v, uint32_t t, uint32_t n, uint32_t vertex)
{
    if ((r->table_count + 1) * 2 > r->table_cap) {
        size_t cap = r->table_cap * 2;
        triple_entry *old = r->table, *table = geo_alloc(r->alloc, cap * sizeof *table);
        if (!table)
            return geo_fail_oom();
        for (size_t i = 0; i < cap; i++)
            table[i].vertex = NONE;
        for (size_t i = 0; i < r->table_cap; i++)
            if (old[i].vertex != NONE) {
                size_t j = triple_hash(old[i].v, old[i].t, old[i].n) & (cap - 1);
                while (table[j].vertex != NONE)
                    j = (j + 1) & (cap - 1);
                table[j] = old[i];
            }
        geo_free(r->alloc, old, r->table_cap * sizeof *old);
        r->table = table;
        r->table_cap = cap;
    }
    size_t mask = r->table_cap - 1, i = triple_hash(v, t, n) & mask;
    while (r->table[i].vertex != NONE)
        i = (i + 1) & mask;
    r->table[i].v = v;
    r->table[i].t = t;
    r->table[i].n = n;
    r->table[i].vertex = vertex;
    r->table_count++;
    return GEO_OK;
}

/* Moves the own triples out of the table into the per-position array. */
static geo_status move_own_triples(obj_reader *r)
{
    r->own = geo_alloc(r->alloc, r->pos_cap * sizeof *r->own);
    if (!r->own)
        return geo_fail_oom();
    for (size_t i = 0; i < r->table_cap; i++) {
        const triple_entry *e = &r->table[i];
        if (e->vertex < EXTRA_BIT) {
            r->own[e->vertex][0] = e->t;
            r->own[e->vertex][1] = e->n;
        }
        r->table[i].vertex = NONE;
    }
    r->table_count = 0;
    r->own_in_table = 0;
    for (size_t i = 0; i < r->extra_count; i++) {
        const triple_entry *e = &r->extra[i];
        geo_status s = table_insert(r, e->v, e->t, e->n, e->vertex);
        if (s)
            return s;
    }
    return GEO_OK;
}

/* The vertex for a triple that is not simply vertex v's usual one. */
static geo_status weld_other(obj_reader *r, uint32_t v, uint32_t t, uint32_t n, bool usual, uint32_t *out)
{
    uint8_t *st = &r->state[v];
    if (*st == V_OWN_TRIPLE && r->own && r->own[v][0] == t && r->own[v][1] == n) {
        *out = v;
        return GEO_OK;
    }
    r->any_uv |= t != NONE;
    r->any_normal |= n != NONE;
    if (*st == V_UNUSED) {
        /* the first triple with this v: it is vertex v's */
        *st = usual ? V_USUAL : V_OWN_TRIPLE;
        *out = v;
        if (usual)
            return GEO_OK;
        if (r->own) {
            r->own[v][0] = t;
            r->own[v][1] = n;
            return GEO_OK;
        }
        geo_status s = table_insert(r, v, t, n, v);
        if (!s && ++r->own_in_table > 4096 && r->own_in_table > r->pos_count / 16)
            s = move_own_triples(r);
        return s;
    }
    uint32_t found = table_find(r, v, t, n);
    if (found != NONE) {
        *out = found;
        return GEO_OK;
    }
    if (r->extra_count == EXTRA_BIT - 1)
        return fail_at(r, "too many vertices (the limit is %u when vt/vn indices differ from v)", EXTRA_BIT);
    if (!grow_array(r->alloc, (void **)&r->extra, &r->extra_cap, r->extra_count + 1, sizeof(triple_entry)))
        return geo_fail_oom();
    uint32_t id = EXTRA_BIT | (uint32_t)r->extra_count;
    triple_entry *e = &r->extra[r->extra_count++];
    e->v = v;
    e->t = t;
    e->n = n;
    e->vertex = id;
    *out = id;
    return table_insert(r, v, t, n, id);
}

static inline geo_status weld(obj_reader *r, uint32_t v, uint32_t t, uint32_t n, uint32_t *out)
{
    bool usual = (r->shape_uv ? t == v : t == NONE) && (r->shape_normal ? n == v : n == NONE);
    if (usual && r->state[v] == V_USUAL) {
        *out = v;
        return GEO_OK;
    }
    return weld_other(r, v, t, n, usual, out);
}

/* The vertex of a corner (indices already checked). */
static inline geo_status resolve_corner(obj_reader *r, uint32_t v, uint32_t t, uint32_t n, uint32_t *out)
{
    if (r->direct) {
        if (!r->shape_known) {
            r->shape_known = true;
            r->shape_uv = t != NONE;
            r->shape_normal = n != NONE;
        }
        if ((r->shape_uv ? t == v : t == NONE) && (r->shape_normal ? n == v : n == NONE)) {
            *out = v;
            return GEO_OK;
        }
        geo_status s = start_welding(r);
        if (s)
            return s;
    }
    return weld(r, v, t, n, out);
}

/* Parses one index at *pp against `count` elements (negative: relative). */
static inline geo_status parse_index(obj_reader *r, const char **pp, uint32_t count, const char *what,
                                     const char *plural, uint32_t *out)
{
    const char *p = *pp, *start = *pp;
    bool negative = false;
    if (*p == '-') {
        negative = true;
        p++;
    } else if (*p == '+') {
        p++;
    }
    if (!is_digit(*p)) {
        char tok[40];
        return fail_at(r, "malformed %s index '%s'", what, token_text(*pp, tok, sizeof tok));
    }
    while (*p == '0' && is_digit(p[1]))
        p++;
    const char *first = p;
    uint64_t v = 0;
    while (is_digit(*p))
        v = v * 10 + (uint64_t)(*p++ - '0'); /* wraps only past 19 digits, caught below */
    *pp = p;
    if (p - first > 10)
        v = UINT64_MAX;
    if (v == 0)
        return fail_at(r, "%s index 0 is invalid (OBJ indices start at 1)", what);
    if (v > count) {
        if (v == UINT64_MAX)
        {
            char tok[40];
            return fail_at(r, "%s index %s out of range (%u %s)", what, token_text(start, tok, sizeof tok),
                           count, plural);
        }
        return fail_at(r, "%s index %s%llu out of range (%u %s)", what, negative ? "-" : "",
                       (unsigned long long)v, count, plural);
    }
    *out = negative ? (uint32_t)(count - v) : (uint32_t)(v - 1);
    return GEO_OK;
}

/* Parses a v, v/vt, v//vn or v/vt/vn corner and returns its vertex. */
static inline geo_status parse_corner(obj_reader *r, const char **pp, uint32_t *out)
{
    const char *start = *pp;
    uint32_t v = 0, t = NONE, n = NONE;
    geo_status s = parse_index(r, pp, r->pos_count, "vertex", "vertices", &v);
    if (s)
        return s;
    const char *p = *pp;
    if (*p == '/') {
        p++;
        if (*p != '/') {
            s = parse_index(r, &p, r->tex_count, "texture coordinate", "texture coordinates", &t);
            if (s)
                return s;
        }
        if (*p == '/') {
            p++;
            s = parse_index(r, &p, r->nrm_count, "normal", "normals", &n);
            if (s)
                return s;
        }
    }
    if (!ends_token(*p)) {
        char tok[40];
        return fail_at(r, "malformed corner '%s'", token_text(start, tok, sizeof tok));
    }
    *pp = p;
    return resolve_corner(r, v, t, n, out);
}

static geo_status grow_faces(obj_reader *r)
{
    geo_mesh *m = r->mesh;
    size_t old = r->face_cap, cap = old * 2;
    if (cap > NONE - 1)
        cap = NONE - 1;
    const geo_allocator *a = r->alloc;
    uint32_t *off = geo_realloc(a, m->face_offsets, (old + 1) * 4, (cap + 1) * 4);
    if (!off)
        return geo_fail_oom();
    m->face_offsets = off;
    if (!resize(a, (void **)&m->face_materials, old, cap, 4) || !resize(a, (void **)&m->face_smoothing, old, cap, 4))
        return geo_fail_oom();
    r->face_cap = cap;
    m->face_capacity = (uint32_t)cap;
    return GEO_OK;
}

static geo_status parse_face(obj_reader *r, const char **pp)
{
    geo_mesh *m = r->mesh;
    const char *p = *pp;
    uint32_t base = m->face_offsets[m->face_count];
    size_t count = base;
    for (;;) {
        p = skip_blanks(p, &r->line);
        if (is_eol(*p))
            break;
        if (count == r->index_cap) {
            if (count == NONE)
                return fail_at(r, "too many face corners (the limit is %u)", NONE);
            size_t cap = r->index_cap;
            if (!grow_array(r->alloc, (void **)&m->indices, &cap, count + 1, 4))
                return geo_fail_oom();
            if (cap > NONE)
                cap = NONE;
            r->index_cap = cap;
            m->index_capacity = (uint32_t)cap;
        }
        r->pending = m->indices + base;
        r->pending_count = count - base;
        geo_status s = parse_corner(r, &p, &m->indices[count]);
        if (s)
            return s;
        count++;
    }
    r->pending_count = 0;
    *pp = p;
    if (count - base < 3)
        return fail_at(r, "a face needs at least 3 vertices, got %u", (unsigned)(count - base));
    if (m->face_count == NONE - 1)
        return fail_at(r, "too many faces (the limit is %u)", NONE - 1);
    if (m->face_count == r->face_cap) {
        geo_status s = grow_faces(r);
        if (s)
            return s;
    }
    uint32_t f = m->face_count++;
    m->face_offsets[f + 1] = (uint32_t)count;
    if (m->face_materials)
        m->face_materials[f] = r->material;
    if (m->face_smoothing)
        m->face_smoothing[f] = r->smoothing;
    if (m->group_count)
        m->groups[m->group_count - 1].face_count++;
    r->stats->faces++;
    return GEO_OK;
}

/* The mesh's line and point lists, appended directly: during 1:1 reading the
 * vertices are still the reader's, so geo_mesh_add_line's check cannot run. */
static geo_status append_line(obj_reader *r, const uint32_t *corners, uint32_t count)
{
    geo_mesh *m = r->mesh;
    uint64_t base = m->line_count ? m->line_offsets[m->line_count] : 0;
    if (base + count > NONE || m->line_count >= NONE - 2)
        return fail_at(r, "too many line vertices (the limit is %u)", NONE);
    size_t cap = m->line_capacity, icap = m->line_index_capacity;
    if (!grow_array(r->alloc, (void **)&m->line_offsets, &cap, (size_t)m->line_count + 2, 4) ||
        !grow_array(r->alloc, (void **)&m->line_indices, &icap, (size_t)(base + count), 4))
        return geo_fail_oom();
    m->line_capacity = (uint32_t)(cap < NONE ? cap : NONE);
    m->line_index_capacity = (uint32_t)(icap < NONE ? icap : NONE);
    memcpy(m->line_indices + base, corners, (size_t)count * 4);
    m->line_offsets[m->line_count] = (uint32_t)base;
    m->line_offsets[m->line_count + 1] = (uint32_t)(base + count);
    m->line_count++;
    return GEO_OK;
}

static geo_status append_points(obj_reader *r, const uint32_t *corners, uint32_t count)
{
    geo_mesh *m = r->mesh;
    if ((uint64_t)m->point_count + count > NONE)
        return fail_at(r, "too many points (the limit is %u)", NONE);
    size_t cap = m->point_capacity;
    if (!grow_array(r->alloc, (void **)&m->point_indices, &cap, (size_t)m->point_count + count, 4))
        return geo_fail_oom();
    m->point_capacity = (uint32_t)(cap < NONE ? cap : NONE);
    memcpy(m->point_indices + m->point_count, corners, (size_t)count * 4);
    m->point_count += count;
    return GEO_OK;
}

/* `l` and `p`: corners into a scratch list, then onto the mesh's lists. */
static geo_status parse_line_or_points(obj_reader *r, const char **pp, bool line)
{
    const char *p = *pp;
    uint32_t *corners = NULL;
    size_t count = 0, cap = 0;
    geo_status s = GEO_OK;
    for (;;) {
        p = skip_blanks(p, &r->line);
        if (is_eol(*p))
            break;
        if (!grow_array(r->alloc, (void **)&corners, &cap, count + 1, 4)) {
            s = geo_fail_oom();
            break;
        }
        r->pending = corners;
        r->pending_count = count;
        s = parse_corner(r, &p, &corners[count]);
        if (s)
            break;
        count++;
    }
    r->pending_count = 0;
    if (!s && line && count < 2)
        s = fail_at(r, "a line needs at least 2 vertices, got %u", (unsigned)count);
    if (!s && !line && count < 1)
        s = fail_at(r, "a point statement needs at least 1 vertex");
    if (!s && count > UINT32_MAX)
        s = fail_at(r, "too many vertices in one element");
    if (!s && line) {
        s = append_line(r, corners, (uint32_t)count);
        r->stats->lines_elements++;
    }
    if (!s && !line) {
        s = append_points(r, corners, (uint32_t)count);
        r->stats->points += count;
    }
    geo_free(r->alloc, corners, cap * 4);
    *pp = p;
    return s;
}

static geo_status begin_group(obj_reader *r, const char *name)
{
    geo_mesh *m = r->mesh;
    /* A group that got no faces (a `g` right after an `o`, say) is replaced. */
    if (m->group_count && m->groups[m->group_count - 1].face_count == 0) {
        m->group_count--;
        free_text(m->allocator, m->groups[m->group_count].name);
    }
    return geo_mesh_begin_group(m, name);
}

static geo_status enable_face_array(obj_reader *r, uint32_t **array, uint32_t fill)
{
    geo_mesh *m = r->mesh;
    *array = geo_alloc(r->alloc, r->face_cap * 4);
    if (!*array)
        return geo_fail_oom();
    for (uint32_t f = 0; f < m->face_count; f++)
        (*array)[f] = fill;
    return GEO_OK;
}

static geo_status use_material(obj_reader *r, const char *name)
{
    geo_mesh *m = r->mesh;
    if (r->material_name && strcmp(r->material_name, name) == 0)
        return GEO_OK;
    uint32_t id = find_material(m, name);
    if (id == NONE) {
        if (!r->warned_undefined_material) {
            add_warning(r->stats, "%s:%llu: material '%s' is not defined in a material library", r->name,
                        (unsigned long long)r->line, name);
            r->warned_undefined_material = true;
        }
        geo_material mat;
        geo_material_init(&mat);
        mat.name = (char *)(uintptr_t)name;
        geo_status s = geo_mesh_add_material(m, &mat, &id);
        if (s)
            return s;
    }
    if (!m->face_materials) {
        geo_status s = enable_face_array(r, &m->face_materials, GEO_NO_MATERIAL);
        if (s)
            return s;
    }
    char *copy = dup_text(r->alloc, name);
    if (!copy)
        return geo_fail_oom();
    free_text(r->alloc, r->material_name);
    r->material_name = copy;
    r->material = id;
    return GEO_OK;
}

static geo_status read_file_whole(const geo_allocator *a, const char *path, char **data, size_t *size,
                                  size_t *capacity)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    size_t cap = 1 << 16, n = 0;
    char *buf = geo_alloc(a, cap);
    while (buf) {
        n += fread(buf + n, 1, cap - n, f);
        if (n < cap)
            break;
        char *b = geo_realloc(a, buf, cap, cap * 2);
        if (!b) {
            geo_free(a, buf, cap);
            buf = NULL;
            break;
        }
        buf = b;
        cap *= 2;
    }
    bool failed = ferror(f);
    fclose(f);
    if (!buf)
        return geo_fail_oom();
    if (failed) {
        geo_free(a, buf, cap);
        return geo_fail(GEO_ERR_IO, "%s: read error", path);
    }
    *data = buf;
    *size = n;
    *capacity = cap;
    return GEO_OK;
}

static geo_status load_library(obj_reader *r, const char *dir, size_t dir_len, const char *file, bool *found)
{
    const geo_allocator *a = r->alloc;
    size_t n = strlen(file);
    char *path = geo_alloc(a, dir_len + n + 1);
    if (!path)
        return geo_fail_oom();
    memcpy(path, dir, dir_len);
    memcpy(path + dir_len, file, n + 1);
    char *data = NULL;
    size_t size = 0, capacity = 0;
    *found = false;
    /* A library that cannot be read or parsed only costs the materials, but
     * running out of memory fails the whole read. */
    geo_status s = read_file_whole(a, path, &data, &size, &capacity);
    if (s == GEO_OK) {
        *found = true;
        s = geo_mtl_read_memory(data, size, path, r->mesh, r->stats);
        if (s && s != GEO_ERR_OUT_OF_MEMORY)
            add_warning(r->stats, "%s:%llu: material library not used: %s", r->name, (unsigned long long)r->line,
                        geo_last_error());
        geo_free(a, data, capacity);
    }
    geo_free(a, path, dir_len + n + 1);
    return s == GEO_ERR_OUT_OF_MEMORY ? s : GEO_OK;
}

/* mtllib: relative to the OBJ's directory. The whole text is tried as one
 * name first (names may hold spaces), then as a list of names. */
static geo_status parse_mtllib(obj_reader *r, const char *text)
{
    geo_mesh *m = r->mesh;
    if (!m->material_library) {
        m->material_library = dup_text(m->allocator, text);
        if (!m->material_library)
            return geo_fail_oom();
    }
    if (r->options->skip_materials)
        return GEO_OK;
    if (strcmp(r->name, "-") == 0 || strcmp(r->name, "<memory>") == 0) {
        add_warning(r->stats, "%s:%llu: material library '%s' not loaded (no directory to look in)", r->name,
                    (unsigned long long)r->line, text);
        return GEO_OK;
    }
    const char *slash = strrchr(r->name, '/');
    size_t dir_len = slash ? (size_t)(slash - r->name) + 1 : 0;
    bool found;
    geo_status s = load_library(r, r->name, dir_len, text, &found);
    if (s || found || !strpbrk(text, " \t"))
        goto done;
    char *list = dup_text(r->alloc, text);
    if (!list)
        return geo_fail_oom();
    bool all = true;
    for (char *save = NULL, *tok = strtok_r(list, " \t", &save); tok && !s; tok = strtok_r(NULL, " \t", &save)) {
        bool one;
        s = load_library(r, r->name, dir_len, tok, &one);
        all &= one;
        found |= one;
    }
    geo_free(r->alloc, list, strlen(text) + 1);
    if (found && !all)
        add_warning(r->stats, "%s:%llu: some of the material libraries '%s' were not found", r->name,
                    (unsigned long long)r->line, text);
    if (found)
        return s;
done:
    if (!s && !found)
        add_warning(r->stats, "%s:%llu: material library '%s' not found", r->name, (unsigned long long)r->line, text);
    return s;
}

static geo_status parse_smoothing(obj_reader *r, const char *text)
{
    uint32_t id;
    if (strcmp(text, "off") == 0 || strcmp(text, "0") == 0 || text[0] == '\0') {
        id = 0;
    } else {
        char *end;
        errno = 0;
        unsigned long long v = is_digit(text[0]) ? strtoull(text, &end, 10) : 0;
        if (!is_digit(text[0]) || *end || errno || v > UINT32_MAX)
            return fail_at(r, "malformed smoothing group '%.40s'", text);
        id = (uint32_t)v;
    }
    if (id && !r->mesh->face_smoothing) {
        geo_status s = enable_face_array(r, &r->mesh->face_smoothing, 0);
        if (s)
            return s;
    }
    r->smoothing = id;
    return GEO_OK;
}

static geo_status parse_vertex_statement(obj_reader *r, const char **p, int kind)
{
    float v[7];
    int n = parse_floats(p, r->end, &r->line, r->name, v, kind == 0 ? 7 : 3);
    if (n < 0)
        return GEO_ERR_INVALID_DATA;
    if (kind == 0) {
        if (n != 3 && n != 4 && n != 6)
            return fail_at(r, "v needs x y z, x y z w or x y z r g b; got %d numbers", n);
        r->stats->positions++;
        return add_position(r, v, n);
    }
    if (kind == 1) {
        if (n < 1)
            return fail_at(r, "vt needs u [v [w]]");
        if (r->tex_count == NONE - 1)
            return fail_at(r, "too many texture coordinates");
        if (!grow_array(r->alloc, (void **)&r->tex, &r->tex_cap, (size_t)r->tex_count + 1, 8))
            return geo_fail_oom();
        r->tex[(size_t)r->tex_count * 2] = v[0];
        r->tex[(size_t)r->tex_count * 2 + 1] = n > 1 ? v[1] : 0.0f;
        r->tex_count++;
        r->stats->texcoords++;
        return GEO_OK;
    }
    if (n != 3)
        return fail_at(r, "vn needs 3 numbers, got %d", n);
    if (r->nrm_count == NONE - 1)
        return fail_at(r, "too many normals");
    if (!grow_array(r->alloc, (void **)&r->nrm, &r->nrm_cap, (size_t)r->nrm_count + 1, 12))
        return geo_fail_oom();
    memcpy(r->nrm + (size_t)r->nrm_count * 3, v, 12);
    r->nrm_count++;
    r->stats->normals++;
    return GEO_OK;
}

/* Parses the complete lines in [p, end); end[-1] is a line break and *end is
 * readable (a terminator or the next data byte). */
static geo_status parse_lines(obj_reader *r, const char *p, const char *end)
{
    geo_status s = GEO_OK;
    r->end = end;
    while (p < end) {
        p = skip_blanks(p, &r->line);
        const char c = *p;
        if (c == '\n' || c == '\r') {
            p += eol_length(p);
            r->line++;
            continue;
        }
        if (c == 'v' && ends_token(p[1])) {
            p++;
            s = parse_vertex_statement(r, &p, 0);
        } else if (c == 'f' && ends_token(p[1])) {
            p++;
            s = parse_face(r, &p);
        } else if (c == 'v' && p[1] == 't' && ends_token(p[2])) {
            p += 2;
            s = parse_vertex_statement(r, &p, 1);
        } else if (c == 'v' && p[1] == 'n' && ends_token(p[2])) {
            p += 2;
            s = parse_vertex_statement(r, &p, 2);
        } else if (c == '#') {
            p = skip_to_eol(p, &r->line);
        } else {
            const char *kw = p;
            while (!ends_token(*p))
                p++;
            size_t n = (size_t)(p - kw);
            if (keyword_is(kw, n, "l") || keyword_is(kw, n, "p")) {
                s = parse_line_or_points(r, &p, kw[0] == 'l');
            } else if (keyword_is(kw, n, "g") || keyword_is(kw, n, "o")) {
                s = read_rest(&p, &r->line, &r->text);
                if (!s)
                    s = begin_group(r, r->text.size ? r->text.data : "default");
            } else if (keyword_is(kw, n, "usemtl")) {
                s = read_rest(&p, &r->line, &r->text);
                if (!s)
                    s = use_material(r, r->text.size ? r->text.data : "default");
            } else if (keyword_is(kw, n, "mtllib")) {
                s = read_rest(&p, &r->line, &r->text);
                if (!s && r->text.size)
                    s = parse_mtllib(r, r->text.data);
            } else if (keyword_is(kw, n, "s")) {
                s = read_rest(&p, &r->line, &r->text);
                if (!s)
                    s = parse_smoothing(r, r->text.data);
            } else {
                if (!r->unknown++) {
                    r->unknown_line = r->line;
                    snprintf(r->unknown_kw, sizeof r->unknown_kw, "%.*s", (int)(n < 24 ? n : 24), kw);
                }
                p = skip_to_eol(p, &r->line);
            }
        }
        if (s)
            return s;
        p = skip_blanks(p, &r->line);
        if (!is_eol(*p)) {
            char tok[40];
            return fail_at(r, "unexpected '%s'", token_text(p, tok, sizeof tok));
        }
    }
    return GEO_OK;
}

/* Where the complete logical lines of buf[0, len) end: just after the last
 * line break that is not joined by '\' and is not a '\r' at the very end
 * (whose '\n' may be in the next read). 0 when there is none. */
static size_t complete_lines(const char *buf, size_t len)
{
    size_t i = len;
    while (i > 0) {
        i--;
        char c = buf[i];
        if (c != '\n' && c != '\r')
            continue;
        if (c == '\r' && i + 1 == len)
            continue;
        size_t start = (c == '\n' && i > 0 && buf[i - 1] == '\r') ? i - 1 : i;
        if (start > 0 && buf[start - 1] == '\\')
            continue;
        return i + 1;
    }
    return 0;
}

static geo_status check_encoding(obj_reader *r, const unsigned char *b, size_t n)
{
    if (n >= 2 && ((b[0] == 0xff && b[1] == 0xfe) || (b[0] == 0xfe && b[1] == 0xff)))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:1: UTF-16 encoded file (byte order mark %02X %02X); "
                        "convert it to UTF-8", r->name, b[0], b[1]);
    if (n >= 2 && (b[0] == 0 || b[1] == 0))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:1: NUL bytes at the start: UTF-16 or binary data, not an "
                        "OBJ text file", r->name);
    return GEO_OK;
}

static void free_reader(obj_reader *r)
{
    const geo_allocator *a = r->alloc;
    geo_free(a, r->pos, r->pos_cap * 12);
    geo_free(a, r->col, r->pos_cap * 16);
    geo_free(a, r->tex, r->tex_cap * 8);
    geo_free(a, r->nrm, r->nrm_cap * 12);
    geo_free(a, r->state, r->pos_cap);
    geo_free(a, r->own, r->pos_cap * sizeof *r->own);
    geo_free(a, r->table, r->table_cap * sizeof *r->table);
    geo_free(a, r->extra, r->extra_cap * sizeof *r->extra);
    free_text(a, r->material_name);
    geo_free(a, r->text.data, r->text.capacity);
}

/* Takes *array (capacity `old` elements) for the mesh, resized to `count`;
 * zero-fills from `valid` on. */
static float *take_array(obj_reader *r, float **array, size_t old, size_t count, size_t valid, size_t comps)
{
    size_t n = count ? count : 1;
    float *p = geo_realloc(r->alloc, *array, old * comps * 4, n * comps * 4);
    if (!p)
        return NULL;
    *array = NULL;
    if (valid < count)
        memset(p + valid * comps, 0, (count - valid) * comps * 4);
    return p;
}

/* Moves the arrays into the mesh: no copy of the large ones. The file's
 * vt/vn arrays become the per-vertex uvs/normals when the usual triple
 * indexes them like v; vertices with a triple of their own, and the extra
 * vertices (appended, corners renumbered), are patched in, their values
 * gathered first because the patched arrays are those same file arrays. */
static geo_status finish_mesh(obj_reader *r)
{
    geo_mesh *m = r->mesh;
    const size_t np = r->pos_count, ne = r->extra_count, nv = np + ne;
    if (nv > UNSET)
        return geo_fail(GEO_ERR_LIMIT, "%s: too many vertices (%zu; the limit is %u)", r->name, nv, UNSET);
    const bool has_uv = r->direct ? r->shape_uv : r->any_uv;
    const bool has_normal = r->direct ? r->shape_normal : r->any_normal;

    /* With many own triples (r->own) the attributes are gathered into new
     * arrays; otherwise the few differing vertices are patched. */
    const bool gather = r->own != NULL;
    size_t np_own = 0;
    for (size_t i = 0; !r->direct && !gather && i < r->table_cap; i++)
        np_own += r->table[i].vertex < EXTRA_BIT;
    const size_t k = gather ? 0 : np_own + ne;
    const geo_allocator *a = r->alloc;
    uint32_t *patch_vertex = k ? geo_alloc(a, k * 4) : NULL;
    float *patch_uv = k && has_uv ? geo_alloc(a, k * 8) : NULL;
    float *patch_nrm = k && has_normal ? geo_alloc(a, k * 12) : NULL;
    if (k && (!patch_vertex || (has_uv && !patch_uv) || (has_normal && !patch_nrm))) {
        geo_free(a, patch_vertex, k * 4);
        geo_free(a, patch_uv, k * 8);
        geo_free(a, patch_nrm, k * 12);
        return geo_fail_oom();
    }
    size_t j = 0;
    for (size_t pass = 0; pass < 2; pass++) {
        const triple_entry *list = pass == 0 ? r->table : r->extra;
        size_t count = r->direct || gather ? 0 : pass == 0 ? r->table_cap : ne;
        for (size_t i = 0; i < count; i++) {
            const triple_entry *e = &list[i];
            if (pass == 0 && e->vertex >= EXTRA_BIT)
                continue; /* empty slot, or an extra vertex (the second pass) */
            patch_vertex[j] = e->vertex < EXTRA_BIT ? e->vertex : (uint32_t)(np + (e->vertex & ~EXTRA_BIT));
            if (patch_uv) {
                patch_uv[j * 2] = e->t != NONE ? r->tex[(size_t)e->t * 2] : 0.0f;
                patch_uv[j * 2 + 1] = e->t != NONE ? r->tex[(size_t)e->t * 2 + 1] : 0.0f;
            }
            if (patch_nrm)
                for (int c = 0; c < 3; c++)
                    patch_nrm[j * 3 + c] = e->n != NONE ? r->nrm[(size_t)e->n * 3 + c] : 0.0f;
            j++;
        }
    }

    float *pos = take_array(r, &r->pos, r->pos_cap, nv, np, 3);
    float *col = r->col ? take_array(r, &r->col, r->pos_cap, nv, np, 4) : NULL;
    float *uv = NULL, *nrm = NULL;
    if (gather) {
        for (int a = 0; a < 2; a++) {
            const bool has = a == 0 ? has_uv : has_normal, shape = a == 0 ? r->shape_uv : r->shape_normal;
            const size_t comps = a == 0 ? 2 : 3;
            const float *raw = a == 0 ? r->tex : r->nrm;
            float *out = has ? geo_alloc(r->alloc, (nv ? nv : 1) * comps * 4) : NULL;
            if (out) {
                for (size_t v = 0; v < nv; v++) {
                    uint32_t i;
                    if (v >= np)
                        i = a == 0 ? r->extra[v - np].t : r->extra[v - np].n;
                    else if (r->state[v] == V_USUAL)
                        i = shape ? (uint32_t)v : NONE;
                    else if (r->state[v] == V_OWN_TRIPLE)
                        i = r->own[v][a];
                    else
                        i = NONE;
                    for (size_t c = 0; c < comps; c++)
                        out[v * comps + c] = i != NONE ? raw[(size_t)i * comps + c] : 0.0f;
                }
            }
            if (a == 0)
                uv = out;
            else
                nrm = out;
        }
    } else {
        if (has_uv)
            uv = r->shape_uv ? take_array(r, &r->tex, r->tex_cap, nv, np < r->tex_count ? np : r->tex_count, 2)
                             : zeroed_floats(r->alloc, nv * 2);
        if (has_normal)
            nrm = r->shape_normal
                      ? take_array(r, &r->nrm, r->nrm_cap, nv, np < r->nrm_count ? np : r->nrm_count, 3)
                      : zeroed_floats(r->alloc, nv * 3);
    }
    uint32_t *origin = ne ? geo_alloc(r->alloc, nv * 4) : NULL;
    /* hand over what was taken even on failure, so the mesh frees it */
    m->positions = pos;
    m->colors = col;
    m->uvs = uv;
    m->normals = nrm;
    m->vertex_origin = origin;
    m->vertex_capacity = (uint32_t)(nv ? nv : 1);
    if (!pos || (r->col && !col) || (has_uv && !uv) || (has_normal && !nrm) || (ne && !origin)) {
        m->vertex_count = 0;
        geo_free(a, patch_vertex, k * 4);
        geo_free(a, patch_uv, k * 8);
        geo_free(a, patch_nrm, k * 12);
        return geo_fail_oom();
    }
    if (!r->direct && !gather)
        for (size_t v = 0; v < np; v++)
            if (r->state[v] == V_UNUSED) {
                /* no corner names it: no attribute either */
                if (uv)
                    uv[v * 2] = uv[v * 2 + 1] = 0.0f;
                if (nrm)
                    nrm[v * 3] = nrm[v * 3 + 1] = nrm[v * 3 + 2] = 0.0f;
            }
    for (size_t i = 0; i < k; i++) {
        size_t v = patch_vertex[i];
        if (uv)
            memcpy(uv + v * 2, patch_uv + i * 2, 8);
        if (nrm)
            memcpy(nrm + v * 3, patch_nrm + i * 3, 12);
    }
    geo_free(a, patch_vertex, k * 4);
    geo_free(a, patch_uv, k * 8);
    geo_free(a, patch_nrm, k * 12);
    for (size_t e = 0; e < ne; e++) {
        size_t i = np + e, v = r->extra[e].v;
        memcpy(pos + i * 3, pos + v * 3, 12);
        if (col)
            memcpy(col + i * 4, col + v * 4, 16);
    }
    if (ne) {
        for (size_t i = 0; i < np; i++)
            origin[i] = (uint32_t)i;
        for (size_t e = 0; e < ne; e++)
            origin[np + e] = r->extra[e].v;
        uint32_t *lists[3] = {m->indices, m->line_indices, m->point_indices};
        size_t counts[3] = {m->face_offsets[m->face_count], m->line_count ? m->line_offsets[m->line_count] : 0,
                            m->point_count};
        for (int l = 0; l < 3; l++)
            for (size_t i = 0; i < counts[l]; i++)
                if (lists[l][i] & EXTRA_BIT)
                    lists[l][i] = (uint32_t)(np + (lists[l][i] & ~EXTRA_BIT));
    }
    m->vertex_count = (uint32_t)nv;
    r->stats->welded_vertices = (uint32_t)nv;
    return GEO_OK;
}

geo_status geo_obj_read_stream(FILE *in, const char *name, const geo_read_options *options, geo_mesh *mesh,
                               geo_read_stats *stats)
{
    obj_reader r;
    memset(&r, 0, sizeof r);
    r.name = name;
    r.options = options;
    r.mesh = mesh;
    r.stats = stats;
    r.alloc = mesh->allocator;
    r.text.allocator = mesh->allocator;
    r.line = 1;
    r.material = GEO_NO_MATERIAL;
    r.direct = true;
    r.face_cap = mesh->face_capacity;
    r.index_cap = mesh->index_capacity;
    if (r.face_cap == 0)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: mesh not created by geo_mesh_create", name);

    size_t cap = READ_CHUNK, len = 0;
    char *buf = geo_alloc(r.alloc, cap + 4); /* room for added line breaks and a terminator */
    if (!buf)
        return geo_fail_oom();
    geo_status s = GEO_OK;
    bool first = true, eof = false;
    while (!s && !eof) {
        if (len == cap) {
            /* a single line longer than the buffer */
            char *b = geo_realloc(r.alloc, buf, cap + 4, cap * 2 + 4);
            if (!b) {
                s = geo_fail_oom();
                break;
            }
            buf = b;
            cap *= 2;
        }
        size_t got = fread(buf + len, 1, cap - len, in);
        if (got < cap - len) {
            if (ferror(in)) {
                s = geo_fail(GEO_ERR_IO, "%s: read error: %s", name, strerror(errno));
                break;
            }
            eof = true;
        }
        stats->bytes += got;
        len += got;
        size_t start = 0;
        if (first && (len >= 3 || eof)) {
            first = false;
            s = check_encoding(&r, (const unsigned char *)buf, len);
            if (s)
                break;
            if (len >= 3 && (unsigned char)buf[0] == 0xef && (unsigned char)buf[1] == 0xbb &&
                (unsigned char)buf[2] == 0xbf)
                start = 3;
        } else if (first) {
            continue;
        }
        size_t cut;
        if (eof) {
            /* the last line may lack its line break: add one, and a terminator */
            if (len == start || !is_eol(buf[len - 1]))
                buf[len++] = '\n';
            /* A '\' before that last line break would join it to nothing:
             * end with one more (two, as a lone '\r' and '\n' pair up). */
            size_t e = len - 1;
            if (buf[e] == '\n' && e > start && buf[e - 1] == '\r')
                e--;
            if (e > start && buf[e - 1] == '\\') {
                buf[len++] = '\n';
                buf[len++] = '\n';
            }
            cut = len;
            buf[len] = '\0';
        } else {
            cut = complete_lines(buf + start, len - start);
            if (cut == 0)
                continue; /* no complete line yet: read more (growing the buffer) */
            cut += start;
        }
        if (memchr(buf + start, '\0', cut - start)) {
            size_t z = (size_t)((char *)memchr(buf + start, '\0', cut - start) - buf);
            uint64_t line = r.line;
            for (size_t i = start; i < z; i++)
                line += buf[i] == '\n' || (buf[i] == '\r' && buf[i + 1] != '\n');
            s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: NUL byte in the text (binary or UTF-16 data?)", name,
                         (unsigned long long)line);
            break;
        }
        s = parse_lines(&r, buf + start, buf + cut);
        memmove(buf, buf + cut, len - cut);
        len -= cut;
    }
    geo_free(r.alloc, buf, cap + 4);
    stats->lines = r.line > 1 ? r.line - 1 : 0;
    if (!s && r.pos_count == 0)
        s = geo_fail(GEO_ERR_INVALID_DATA, "%s: no vertices (an empty file or not an OBJ file)", name);
    if (!s)
        s = finish_mesh(&r);
    if (!s && r.unknown)
        add_warning(stats, "%s:%llu: skipped %llu unknown statement(s), the first '%s'", name,
                    (unsigned long long)r.unknown_line, (unsigned long long)r.unknown, r.unknown_kw);
    free_reader(&r);
    return s;
}

/* ---- OBJ writing -------------------------------------------------------- */

/* Text is formatted into a large buffer and written in big chunks. */
#define WRITE_CHUNK ((size_t)1 << 20)
#define WRITE_SLACK 4096 /* room for one statement's fixed part */

typedef struct obj_writer {
    FILE *out;
    char *buf;
    size_t len;
    bool failed;
} obj_writer;

static void flush_out(obj_writer *w)
{
    if (w->len && !w->failed && fwrite(w->buf, 1, w->len, w->out) != w->len)
        w->failed = true;
    w->len = 0;
}

static inline void reserve_out(obj_writer *w, size_t n)
{
    if (w->len + n > WRITE_CHUNK + WRITE_SLACK - 64)
        flush_out(w);
}

static void put_text(obj_writer *w, const char *text)
{
    size_t n = strlen(text);
    while (n) {
        reserve_out(w, 1);
        size_t room = WRITE_CHUNK + WRITE_SLACK - 64 - w->len;
        size_t k = n < room ? n : room;
        memcpy(w->buf + w->len, text, k);
        w->len += k;
        text += k;
        n -= k;
    }
}

static inline void put_char(obj_writer *w, char c) { w->buf[w->len++] = c; }

static inline void put_float(obj_writer *w, float v)
{
    w->len += (size_t)geo_format_float(w->buf + w->len, v);
}

/* Decimal digits of v into tmp (right-aligned in 10 bytes); returns the count. */
static inline int u32_digits(uint32_t v, char tmp[10])
{
    static const char pairs[] = "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
                                "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
                                "8081828384858687888990919293949596979899";
    char *p = tmp + 10;
    while (v >= 100) {
        uint32_t r = v % 100;
        v /= 100;
        p -= 2;
        memcpy(p, pairs + 2 * r, 2);
    }
    if (v >= 10) {
        p -= 2;
        memcpy(p, pairs + 2 * v, 2);
    } else {
        *--p = (char)('0' + v);
    }
    return (int)(tmp + 10 - p);
}

static inline void put_u32(obj_writer *w, uint32_t v)
{
    char tmp[10];
    int n = u32_digits(v, tmp);
    memcpy(w->buf + w->len, tmp + 10 - n, (size_t)n);
    w->len += (size_t)n;
}

/* One corner in the form shared by f, l and p: i, i/i, i//i or i/i/i (the
 * same welded index for v, vt and vn), formatted once. */
static inline void put_corner(obj_writer *w, uint32_t index, bool uvs, bool normals)
{
    char tmp[10];
    int n = u32_digits(index + 1, tmp);
    const char *d = tmp + 10 - n;
    char *p = w->buf + w->len;
    memcpy(p, d, (size_t)n);
    p += n;
    if (uvs || normals) {
        *p++ = '/';
        if (uvs) {
            memcpy(p, d, (size_t)n);
            p += n;
        }
        if (normals) {
            *p++ = '/';
            memcpy(p, d, (size_t)n);
            p += n;
        }
    }
    w->len = (size_t)(p - w->buf);
}

static void put_floats_line(obj_writer *w, const char *keyword, const float *v, int n)
{
    reserve_out(w, 16 + (size_t)n * GEO_FLOAT_TEXT_MAX);
    for (const char *k = keyword; *k; k++)
        put_char(w, *k);
    for (int i = 0; i < n; i++) {
        put_char(w, ' ');
        put_float(w, v[i]);
    }
    put_char(w, '\n');
}

static bool all_finite(const float *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return false;
    return true;
}

/* The name newmtl and usemtl use: an empty name would not read back. */
static const char *material_name(const geo_material *m) { return m->name && m->name[0] ? m->name : "default"; }

static void put_mtl_color(obj_writer *w, const char *keyword, const float *rgb)
{
    put_floats_line(w, keyword, rgb, 3);
}

static void put_mtl_map(obj_writer *w, const char *keyword, const char *file)
{
    if (!file)
        return;
    put_text(w, keyword);
    put_text(w, " ");
    put_text(w, file);
    put_text(w, "\n");
}

static geo_status write_mtl(const char *mtl_path, const geo_mesh *mesh, char *buf)
{
    for (uint32_t i = 0; i < mesh->material_count; i++) {
        const geo_material *m = &mesh->materials[i];
        if (!all_finite(m->ambient, 3) || !all_finite(m->diffuse, 3) || !all_finite(m->specular, 3) ||
            !all_finite(m->emissive, 3) || !isfinite(m->shininess) || !isfinite(m->opacity) || !isfinite(m->ior))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: material '%s' has a non-finite value", mtl_path, m->name);
    }
    geo_output out;
    geo_status s = geo_output_open(&out, mtl_path, mesh->allocator);
    if (s)
        return s;
    obj_writer w = {out.file, buf, 0, false};
    put_text(&w, "# libgeo " GEO_VERSION_STRING "\n");
    for (uint32_t i = 0; i < mesh->material_count; i++) {
        const geo_material *m = &mesh->materials[i];
        put_text(&w, "\nnewmtl ");
        put_text(&w, material_name(m));
        put_text(&w, "\n");
        put_mtl_color(&w, "Ka", m->ambient);
        put_mtl_color(&w, "Kd", m->diffuse);
        put_mtl_color(&w, "Ks", m->specular);
        put_mtl_color(&w, "Ke", m->emissive);
        put_floats_line(&w, "Ns", &m->shininess, 1);
        put_floats_line(&w, "d", &m->opacity, 1);
        put_floats_line(&w, "Ni", &m->ior, 1);
        reserve_out(&w, 32);
        put_text(&w, "illum ");
        put_u32(&w, (uint32_t)(m->illum < 0 ? 0 : m->illum));
        put_char(&w, '\n');
        put_mtl_map(&w, "map_Ka", m->map_ambient);
        put_mtl_map(&w, "map_Kd", m->map_diffuse);
        put_mtl_map(&w, "map_Ks", m->map_specular);
        put_mtl_map(&w, "map_Ns", m->map_shininess);
        put_mtl_map(&w, "map_d", m->map_opacity);
        put_mtl_map(&w, "map_bump", m->map_bump);
    }
    flush_out(&w);
    if (w.failed) {
        geo_output_abort(&out);
        return geo_fail(GEO_ERR_IO, "%s: write failed", mtl_path);
    }
    return geo_output_commit(&out);
}

/* "<dir>/<stem>.mtl" beside `path`. */
static char *mtl_path_for(const geo_allocator *a, const char *path)
{
    size_t n = strlen(path);
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(path, '.');
    size_t stem = (dot && (!slash || dot > slash)) ? (size_t)(dot - path) : n;
    char *p = geo_alloc(a, stem + 5);
    if (p) {
        memcpy(p, path, stem);
        memcpy(p + stem, ".mtl", 5);
    }
    return p;
}

static int compare_groups(const void *a, const void *b)
{
    const geo_group *x = *(const geo_group *const *)a, *y = *(const geo_group *const *)b;
    if (x->first_face != y->first_face)
        return x->first_face < y->first_face ? -1 : 1;
    return x < y ? -1 : x > y;
}

geo_status geo_obj_write_stream(FILE *out, const char *path, const geo_mesh *mesh, const geo_write_options *options)
{
    const char *name = path ? path : "<stdout>";
    const bool normals = mesh->normals && !options->no_normals;
    const bool uvs = mesh->uvs && !options->no_uvs;
    const bool colors = mesh->colors && !options->no_colors;
    const bool materials = mesh->material_count && !options->no_materials;
    const size_t nv = mesh->vertex_count;
    if ((normals && !all_finite(mesh->normals, nv * 3)) || (uvs && !all_finite(mesh->uvs, nv * 2)) ||
        (colors && !all_finite(mesh->colors, nv * 4)))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: mesh has a non-finite normal, uv or colour", name);

    const geo_allocator *a = mesh->allocator;
    const size_t groups_bytes = ((size_t)mesh->group_count + 1) * sizeof(const geo_group *);
    char *buf = geo_alloc(a, WRITE_CHUNK + WRITE_SLACK);
    const geo_group **groups = geo_alloc(a, groups_bytes);
    char *mtl_path = NULL;
    geo_status s = GEO_OK;
    if (!buf || !groups) {
        s = geo_fail_oom();
        goto done;
    }
    obj_writer w = {out, buf, 0, false};
    put_text(&w, "# libgeo " GEO_VERSION_STRING "\n");
    if (materials && path) {
        mtl_path = mtl_path_for(a, path);
        if (!mtl_path) {
            s = geo_fail_oom();
            goto done;
        }
        s = write_mtl(mtl_path, mesh, buf);
        if (s)
            goto done;
        const char *slash = strrchr(mtl_path, '/');
        put_text(&w, "mtllib ");
        put_text(&w, slash ? slash + 1 : mtl_path);
        put_text(&w, "\n");
    }

    for (size_t i = 0; i < nv; i++) {
        const float *p = mesh->positions + i * 3;
        reserve_out(&w, 8 + 6 * GEO_FLOAT_TEXT_MAX);
        put_char(&w, 'v');
        put_char(&w, ' ');
        put_float(&w, p[0]);
        put_char(&w, ' ');
        put_float(&w, p[1]);
        put_char(&w, ' ');
        put_float(&w, p[2]);
        if (colors) {
            const float *c = mesh->colors + i * 4;
            for (int k = 0; k < 3; k++) {
                put_char(&w, ' ');
                put_float(&w, c[k]);
            }
        }
        put_char(&w, '\n');
    }
    if (uvs)
        for (size_t i = 0; i < nv; i++)
            put_floats_line(&w, "vt", mesh->uvs + i * 2, 2);
    if (normals)
        for (size_t i = 0; i < nv; i++)
            put_floats_line(&w, "vn", mesh->normals + i * 3, 3);

    for (uint32_t g = 0; g < mesh->group_count; g++)
        groups[g] = &mesh->groups[g];
    qsort(groups, mesh->group_count, sizeof *groups, compare_groups);
    uint32_t next_group = 0;
    uint32_t material = GEO_NO_MATERIAL, smoothing = 0;
    const bool face_materials = materials && mesh->face_materials;
    for (uint32_t f = 0; f < mesh->face_count; f++) {
        while (next_group < mesh->group_count && groups[next_group]->first_face <= f) {
            const geo_group *g = groups[next_group++];
            if (g->first_face < f || (g->face_count == 0 && next_group < mesh->group_count &&
                                      groups[next_group]->first_face == f))
                continue; /* overlapping or empty ranges cannot be expressed */
            put_text(&w, "g ");
            put_text(&w, g->name && g->name[0] ? g->name : "default");
            put_text(&w, "\n");
        }
        if (face_materials && mesh->face_materials[f] != material) {
            material = mesh->face_materials[f];
            if (material < mesh->material_count) {
                put_text(&w, "usemtl ");
                put_text(&w, material_name(&mesh->materials[material]));
                put_text(&w, "\n");
            }
        }
        if (mesh->face_smoothing && mesh->face_smoothing[f] != smoothing) {
            smoothing = mesh->face_smoothing[f];
            reserve_out(&w, 16);
            put_char(&w, 's');
            put_char(&w, ' ');
            if (smoothing)
                put_u32(&w, smoothing);
            else
                put_text(&w, "off");
            put_char(&w, '\n');
        }
        const uint32_t *c = geo_mesh_face(mesh, f);
        uint32_t n = geo_mesh_face_size(mesh, f);
        reserve_out(&w, 4);
        put_char(&w, 'f');
        for (uint32_t k = 0; k < n; k++) {
            reserve_out(&w, 40);
            put_char(&w, ' ');
            put_corner(&w, c[k], uvs, normals);
        }
        put_char(&w, '\n');
    }
    for (uint32_t l = 0; l < mesh->line_count; l++) {
        reserve_out(&w, 4);
        put_char(&w, 'l');
        for (uint32_t i = mesh->line_offsets[l]; i < mesh->line_offsets[l + 1]; i++) {
            reserve_out(&w, 40);
            put_char(&w, ' ');
            put_corner(&w, mesh->line_indices[i], uvs, normals);
        }
        put_char(&w, '\n');
    }
    for (uint32_t i = 0; i < mesh->point_count; i++) {
        reserve_out(&w, 40);
        put_char(&w, 'p');
        put_char(&w, ' ');
        put_corner(&w, mesh->point_indices[i], uvs, normals);
        put_char(&w, '\n');
    }
    flush_out(&w);
    if (w.failed)
        s = geo_fail(GEO_ERR_IO, "%s: write failed: %s", name, strerror(errno));
done:
    geo_free(a, buf, WRITE_CHUNK + WRITE_SLACK);
    geo_free(a, (void *)groups, groups_bytes);
    free_text(a, mtl_path);
    return s;
}
