/* The text layer shared by the OBJ and MTL readers and writers (book §8.2).
 *
 * Reading: scanners over a buffer that ends in a line break and a NUL, so
 * they stop on the terminator instead of checking bounds; a trailing '\'
 * joins a logical line to the next physical one, and every scanner that
 * crosses one counts the line. Writing: text is formatted into one large
 * buffer (WRITE_CHUNK + WRITE_SLACK bytes) and written in big chunks.
 *
 * What the readers and writers call per token or per number is inline here;
 * the rest lives in obj_text.c. */
#ifndef GEO_INTERNAL_OBJ_TEXT_H
#define GEO_INTERNAL_OBJ_TEXT_H

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "geo/io.h"
#include "internal/error.h"
#include "internal/float_text.h"
#include "internal/hash_table.h"

#define NONE UINT32_MAX

/* ---- scanning ------------------------------------------------------------ */

static inline bool is_eol(char c) { return c == '\n' || c == '\r'; }
static inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }
static inline bool is_digit(char c) { return (unsigned char)(c - '0') < 10; }

/* Length of the line break at p (1 or 2 for CRLF); p points at '\r' or '\n'. */
static inline int eol_length(const char *p) { return (p[0] == '\r' && p[1] == '\n') ? 2 : 1; }

/* Skips blanks and '\'-newline continuations (counting the lines they join). */
const char *geo_obj_skip_blanks_slow(const char *p, uint64_t *line);

static inline const char *skip_blanks(const char *p, uint64_t *line)
{
    while (*p == ' ' || *p == '\t')
        p++;
    if (*p == '\\' || is_space(*p))
        p = geo_obj_skip_blanks_slow(p, line);
    return p;
}

/* Skips to the end of the logical line (continuations included), not past it. */
const char *geo_obj_skip_to_eol(const char *p, uint64_t *line);

static inline bool ends_token(char c) { return is_space(c) || is_eol(c) || c == '\\'; }

static inline bool keyword_is(const char *kw, size_t n, const char *word)
{
    return strlen(word) == n && memcmp(kw, word, n) == 0;
}

/* A short printable copy of the token at p for messages. */
const char *geo_obj_token_text(const char *p, char *buf, size_t size);

/* Copies the rest of the logical line (continuations become a space),
 * trimmed, into a growable text buffer; *p is left at the line break. */
typedef struct text_buffer {
    char *data;
    size_t size, capacity;
    const geo_allocator *allocator;
} text_buffer;

geo_status geo_obj_read_rest(const char **pp, uint64_t *line, text_buffer *t);

/* Parses floats up to the end of the line into vals (at most max);
 * returns the count or -1 after recording an error. */
int geo_obj_parse_floats(const char **pp, const char *end, uint64_t *line, const char *name, float *vals, int max);

void geo_obj_warn(geo_read_stats *stats, const char *format, ...) GEO_PRINTF(2, 3);

/* NUL-terminated copies through an allocator; free_text(NULL) is a no-op. */

/* ---- materials (mtl.c) ----------------------------------------------------- */

/* Material names to ids over a mesh's materials, hashed: an OBJ with 160k
 * usemtl names or an MTL with 100k newmtl must not scan the list once per
 * lookup. Materials are only ever appended while reading, so the index
 * catches up on the ones added since its last use (by geo_mesh_add_material
 * or anyone else); the first material of a name wins, as a scan from the
 * front would find it. */
typedef struct geo_material_index {
    id_table table;
    const geo_mesh *mesh;
    uint32_t indexed; /* materials [0, indexed) are in the table */
    bool ready;       /* table allocated (on the first lookup) */
} geo_material_index;

void geo_material_index_init(geo_material_index *ix, const geo_mesh *mesh);
void geo_material_index_free(geo_material_index *ix);
/* *out: the index of the material called `name`, or NONE. Fails only when
 * out of memory. */
geo_status geo_material_index_find(geo_material_index *ix, const char *name, uint32_t *out);

/* geo_mtl_read_memory with the caller's index over `mesh` (the OBJ reader
 * keeps one for usemtl and every library it loads). */
geo_status geo_mtl_read_indexed(const void *data, size_t size, const char *name, geo_mesh *mesh,
                                geo_read_stats *stats, geo_material_index *ix);

/* Whether n bytes at s may be quoted in a message about a file libgeo was
 * pointed at by another (an MTL named by mtllib): short, and only letters,
 * digits and "_.,+-", so no line of a foreign file (a password entry, a
 * terminal escape) is ever echoed. */
bool geo_obj_token_is_plain(const char *s, size_t n);

/* Writes the mesh's materials to `mtl_path` (atomically), formatting
 * through `buf`, a writer buffer the caller owns. */
geo_status geo_mtl_write(const char *mtl_path, const geo_mesh *mesh, char *buf);

/* The name newmtl and usemtl use: an empty name would not read back. */
static inline const char *material_name(const geo_material *m) { return m->name && m->name[0] ? m->name : "default"; }

/* ---- writing --------------------------------------------------------------- */

#define WRITE_CHUNK ((size_t)1 << 20)
#define WRITE_SLACK 4096 /* room for one statement's fixed part */

typedef struct obj_writer {
    FILE *out;
    char *buf; /* WRITE_CHUNK + WRITE_SLACK bytes */
    size_t len;
    bool failed;
} obj_writer;

/* Writes out the buffered text; a failure is remembered in w->failed. */
void geo_obj_flush(obj_writer *w);

/* Makes room for n more bytes (flushing); the put_* calls below do not check. */
static inline void reserve_out(obj_writer *w, size_t n)
{
    if (w->len + n > WRITE_CHUNK + WRITE_SLACK - 64)
        geo_obj_flush(w);
}

/* Text of any length (it reserves as it goes). */
void geo_obj_put_text(obj_writer *w, const char *text);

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

/* "keyword v0 v1 ...\n" (it reserves its room). */
static inline void put_floats_line(obj_writer *w, const char *keyword, const float *v, int n)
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

static inline bool all_finite(const float *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return false;
    return true;
}

#endif
