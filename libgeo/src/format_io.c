/* Buffered input with a known size, text tokens, warnings and buffered
 * output shared by the OFF, PLY and STL readers and writers. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>

#include "internal/alloc.h"
#include "internal/float_text.h"
#include "internal/format_io.h"
#include "internal/int_text.h"

/* Large enough that binary readers issue few reads, small enough that a
 * streamed file does not double the reader's memory. */
#define SOURCE_CHUNK ((size_t)4 << 20)
/* Longest token the tokenizer returns whole; longer ones are clipped, which
 * makes them fail as numbers or keywords instead of growing the buffer. */
#define TOKEN_MAX ((size_t)1 << 16)

static geo_status slurp(geo_source *src)
{
    size_t cap = 1 << 16, used = 0;
    unsigned char *buf = geo_alloc(src->allocator, cap);
    if (!buf)
        return geo_fail_oom();
    for (;;) {
        if (used == cap) {
            if ((uint64_t)cap * 2 > src->memory_limit + (1 << 16)) {
                geo_free(src->allocator, buf, cap);
                return geo_fail(GEO_ERR_LIMIT, "%s: input is larger than the memory limit of %llu bytes",
                                src->name, (unsigned long long)src->memory_limit);
            }
            unsigned char *p = geo_realloc(src->allocator, buf, cap, cap * 2);
            if (!p) {
                geo_free(src->allocator, buf, cap);
                return geo_fail_oom();
            }
            buf = p;
            cap *= 2;
        }
        size_t got = fread(buf + used, 1, cap - used, src->file);
        used += got;
        if (got == 0) {
            if (ferror(src->file)) {
                geo_free(src->allocator, buf, cap);
                return geo_fail(GEO_ERR_IO, "%s: read error: %s", src->name, strerror(errno));
            }
            break;
        }
    }
    src->buf = buf;
    src->capacity = cap;
    src->end = used;
    src->size = used;
    src->exhausted = true;
    return GEO_OK;
}

geo_status geo_source_open(geo_source *src, FILE *in, const char *name, const geo_read_options *options)
{
    memset(src, 0, sizeof *src);
    src->file = in;
    src->name = name;
    src->allocator = options ? options->allocator : NULL;
    src->memory_limit = options && options->memory_limit ? options->memory_limit : GEO_DEFAULT_MEMORY_LIMIT;
    src->line = 1;

    int fd = fileno(in);
    off_t here = ftello(in);
    struct stat st;
    bool known = false;
    if (fd >= 0 && fstat(fd, &st) == 0 && S_ISDIR(st.st_mode))
        return geo_fail(GEO_ERR_IO, "%s: is a directory", name);
    if (fd >= 0 && here >= 0 && fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
        src->size = st.st_size > here ? (uint64_t)(st.st_size - here) : 0;
        known = true;
    } else if (here >= 0 && fseeko(in, 0, SEEK_END) == 0) {
        /* memory streams and other seekable non-files */
        off_t last = ftello(in);
        if (fseeko(in, here, SEEK_SET) != 0)
            return geo_fail(GEO_ERR_IO, "%s: cannot seek: %s", name, strerror(errno));
        if (last >= here) {
            src->size = (uint64_t)(last - here);
            known = true;
        }
    }
    if (!known) {
        clearerr(in);
        return slurp(src); /* a pipe: its size is known once it has been read */
    }
    size_t cap = src->size < SOURCE_CHUNK ? (size_t)src->size + 1 : SOURCE_CHUNK;
    src->buf = geo_alloc(src->allocator, cap);
    if (!src->buf)
        return geo_fail_oom();
    src->capacity = cap;
    return GEO_OK;
}

void geo_source_close(geo_source *src)
{
    geo_free(src->allocator, src->buf, src->capacity);
    src->buf = NULL;
}

size_t geo_source_fill(geo_source *src, size_t count)
{
    for (;;) {
        size_t have = src->end - src->pos;
        if (have >= count || src->exhausted)
            return have;
        if (src->pos > 0) {
            memmove(src->buf, src->buf + src->pos, have);
            src->base += src->pos;
            src->pos = 0;
            src->end = have;
        }
        if (count > src->capacity) {
            size_t cap = src->capacity * 2 > count ? src->capacity * 2 : count;
            unsigned char *p = geo_realloc(src->allocator, src->buf, src->capacity, cap);
            if (!p) {
                src->read_error = true;
                src->exhausted = true;
                return have;
            }
            src->buf = p;
            src->capacity = cap;
        }
        size_t want = src->capacity - src->end;
        size_t got = fread(src->buf + src->end, 1, want, src->file);
        src->end += got;
        if (got < want) {
            if (ferror(src->file))
                src->read_error = true;
            src->exhausted = true;
        }
    }
}

geo_status geo_source_truncated(const geo_source *src, const char *what)
{
    if (src->read_error)
        return geo_fail(GEO_ERR_IO, "%s: read error while reading %s", src->name, what);
    return geo_fail(GEO_ERR_INVALID_DATA, "%s: file ends early (at byte %llu) while reading %s", src->name,
                    (unsigned long long)geo_source_offset(src), what);
}

/* ---- text tokens -------------------------------------------------------- */

static void skip_to_newline(geo_source *src)
{
    for (;;) {
        if (src->pos == src->end && geo_source_fill(src, 1) == 0)
            return;
        const unsigned char *nl = memchr(src->buf + src->pos, '\n', src->end - src->pos);
        if (nl) {
            src->pos = (size_t)(nl - src->buf);
            return;
        }
        src->pos = src->end;
    }
}

/* 1 for the bytes that end a token */
static const unsigned char token_end[256] = {[' '] = 1, ['\t'] = 1, ['\r'] = 1, ['\n'] = 1, ['\v'] = 1, ['\f'] = 1};

bool geo_text_next(geo_source *src, bool cross_lines, char comment, geo_token *tok)
{
    /* an int that no byte equals when there are no comments */
    int comment_byte = comment ? (unsigned char)comment : 256;
    for (;;) {
        if (src->pos == src->end && geo_source_fill(src, 1) == 0)
            return false;
        unsigned char c = src->buf[src->pos];
        if (c == '\n') {
            if (!cross_lines)
                return false;
            src->line++;
            src->pos++;
        } else if (token_end[c]) {
            src->pos++;
        } else if (c == comment_byte) {
            skip_to_newline(src);
        } else {
            break;
        }
    }
    size_t i = src->pos;
    const unsigned char *buf = src->buf;
    for (;;) {
        size_t end = src->end;
        while (i < end && !token_end[buf[i]] && buf[i] != comment_byte)
            i++;
        size_t length = i - src->pos;
        if (i < src->end || src->exhausted || length >= TOKEN_MAX)
            break;
        geo_source_fill(src, length + 1);
        buf = src->buf;
        i = src->pos + length;
        if (src->end - src->pos == length)
            break;
    }
    size_t length = i - src->pos;
    if (length > TOKEN_MAX)
        length = TOKEN_MAX;
    tok->text = (const char *)src->buf + src->pos;
    tok->length = length;
    tok->line = src->line;
    src->pos += length;
    return true;
}

bool geo_text_line(geo_source *src, size_t max_length, const char **text, size_t *length)
{
    size_t scanned = 0;
    for (;;) {
        size_t have = src->end - src->pos;
        const unsigned char *nl = memchr(src->buf + src->pos + scanned, '\n', have - scanned);
        if (nl) {
            size_t n = (size_t)(nl - (src->buf + src->pos));
            *text = (const char *)src->buf + src->pos;
            *length = n > 0 && (*text)[n - 1] == '\r' ? n - 1 : n;
            src->pos += n + 1;
            src->line++;
            return n <= max_length;
        }
        scanned = have;
        if (have > max_length)
            return false;
        if (geo_source_fill(src, have + 1) == have) {
            if (have == 0)
                return false;
            *text = (const char *)src->buf + src->pos; /* last line without a newline */
            *length = have > 0 && (*text)[have - 1] == '\r' ? have - 1 : have;
            src->pos += have;
            return true;
        }
    }
}

void geo_text_skip_line(geo_source *src)
{
    skip_to_newline(src);
    if (src->pos < src->end) {
        src->pos++;
        src->line++;
    }
}

bool geo_token_is(const geo_token *tok, const char *word)
{
    size_t n = strlen(word);
    return tok->length == n && memcmp(tok->text, word, n) == 0;
}

bool geo_token_is_nocase(const geo_token *tok, const char *word)
{
    size_t n = strlen(word);
    if (tok->length != n)
        return false;
    for (size_t i = 0; i < n; i++) {
        char a = tok->text[i], b = word[i];
        if (a >= 'A' && a <= 'Z')
            a = (char)(a - 'A' + 'a');
        if (b >= 'A' && b <= 'Z')
            b = (char)(b - 'A' + 'a');
        if (a != b)
            return false;
    }
    return true;
}

bool geo_token_float(const geo_token *tok, float *out)
{
    const char *next;
    return geo_parse_float(tok->text, tok->text + tok->length, out, &next) && next == tok->text + tok->length;
}

bool geo_token_double(const geo_token *tok, double *out)
{
    const char *next;
    return geo_parse_double(tok->text, tok->text + tok->length, out, &next) &&
           next == tok->text + tok->length;
}

bool geo_token_int64(const geo_token *tok, int64_t *out)
{
    const char *end = tok->text + tok->length, *next;
    int64_t v;
    if (geo_parse_int64(tok->text, end, &v, &next) != GEO_INT_OK || next != end)
        return false;
    *out = v;
    return true;
}

bool geo_token_int_overflows(const geo_token *tok)
{
    const char *end = tok->text + tok->length, *next;
    int64_t v;
    return geo_parse_int64(tok->text, end, &v, &next) == GEO_INT_OVERFLOW && next == end;
}

const char *geo_token_quote(const geo_token *tok, char *buf, size_t size)
{
    size_t n = tok->length < size - 6 ? tok->length : size - 6;
    size_t j = 0;
    buf[j++] = '\'';
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)tok->text[i];
        buf[j++] = c >= 32 && c < 127 ? (char)c : '?';
    }
    if (n < tok->length) {
        memcpy(buf + j, "...", 3);
        j += 3;
    }
    buf[j++] = '\'';
    buf[j] = '\0';
    return buf;
}

geo_status geo_token_fail(const geo_source *src, const geo_token *tok, const char *expected)
{
    char quoted[48];
    geo_token_quote(tok, quoted, sizeof quoted);
    const char *p = tok->text, *end = p + tok->length;
    if (p < end && (*p == '-' || *p == '+'))
        p++;
    if (p < end && (*p == 'n' || *p == 'N' || *p == 'i' || *p == 'I'))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: %s must be a finite number, got %s", src->name,
                        (unsigned long long)tok->line, expected, quoted);
    if (geo_token_int_overflows(tok))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: %s out of range: %s (past a 64-bit integer)", src->name,
                        (unsigned long long)tok->line, expected, quoted);
    double d;
    if (geo_token_double(tok, &d) && (d > FLT_MAX || d < -FLT_MAX))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: %s out of range: %s", src->name,
                        (unsigned long long)tok->line, expected, quoted);
    return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: expected %s, got %s", src->name,
                    (unsigned long long)tok->line, expected, quoted);
}

/* ---- building ----------------------------------------------------------- */

void geo_read_warn(geo_read_stats *stats, const char *format, ...)
{
    if (!stats)
        return;
    if (stats->warning_count < GEO_MAX_WARNINGS) {
        va_list args;
        va_start(args, format);
        vsnprintf(stats->warnings[stats->warning_count], sizeof stats->warnings[0], format, args);
        va_end(args);
    }
    stats->warning_count++;
}

geo_status geo_mesh_start(geo_mesh *mesh, uint64_t vertices, unsigned attributes, uint64_t faces,
                          uint64_t indices)
{
    if (vertices > UINT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "mesh too large: %llu vertices exceed the 32-bit limit",
                        (unsigned long long)vertices);
    if (faces >= UINT32_MAX / 2)
        return geo_fail(GEO_ERR_LIMIT, "mesh too large: %llu faces exceed the 2^31 limit",
                        (unsigned long long)faces);
    if (indices > UINT32_MAX)
        indices = UINT32_MAX;
    geo_status s = geo_mesh_reserve(mesh, (uint32_t)vertices, (uint32_t)faces, (uint32_t)indices);
    if (!s)
        s = geo_mesh_enable_attributes(mesh, attributes);
    if (!s && vertices)
        s = geo_mesh_add_vertices(mesh, (uint32_t)vertices, NULL);
    return s;
}

geo_status geo_check_declared(const geo_source *src, const char *where, const char *what,
                              uint64_t min_file_bytes, uint64_t memory_bytes)
{
    uint64_t remaining = geo_source_remaining(src);
    if (min_file_bytes > remaining)
        return geo_fail(GEO_ERR_INVALID_DATA,
                        "%s:%s: header declares %s, which needs at least %llu bytes, but only %llu bytes follow",
                        src->name, where, what, (unsigned long long)min_file_bytes,
                        (unsigned long long)remaining);
    if (memory_bytes > src->memory_limit)
        return geo_fail(GEO_ERR_LIMIT, "%s:%s: header declares %s, which needs %llu bytes of memory (limit %llu)",
                        src->name, where, what, (unsigned long long)memory_bytes,
                        (unsigned long long)src->memory_limit);
    return GEO_OK;
}

static geo_status check_finite(const float *values, size_t count, size_t width, const char *what,
                               const char *path)
{
    for (size_t i = 0; i < count; i++)
        if (!isfinite(values[i]))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: vertex %zu has a non-finite %s", path, i / width, what);
    return GEO_OK;
}

geo_status geo_check_attributes_finite(const geo_mesh *mesh, const geo_write_options *options, const char *path)
{
    size_t n = mesh->vertex_count;
    geo_status s = GEO_OK;
    path = path ? path : "-";
    if (mesh->normals && !options->no_normals)
        s = check_finite(mesh->normals, n * 3, 3, "normal", path);
    if (!s && mesh->uvs && !options->no_uvs)
        s = check_finite(mesh->uvs, n * 2, 2, "texture coordinate", path);
    if (!s && mesh->colors && !options->no_colors)
        s = check_finite(mesh->colors, n * 4, 4, "colour", path);
    return s;
}

/* ---- writing ------------------------------------------------------------ */

geo_status geo_sink_open(geo_sink *sink, FILE *out, const char *path, const geo_allocator *allocator)
{
    memset(sink, 0, sizeof *sink);
    sink->file = out;
    sink->name = path ? path : "-";
    sink->allocator = allocator;
    sink->capacity = (size_t)1 << 18;
    sink->buf = geo_alloc(allocator, sink->capacity);
    if (!sink->buf)
        return geo_fail_oom();
    return GEO_OK;
}

void geo_sink_flush_buffer(geo_sink *sink)
{
    if (sink->used && fwrite(sink->buf, 1, sink->used, sink->file) != sink->used)
        sink->failed = true;
    sink->used = 0;
}

geo_status geo_sink_close(geo_sink *sink)
{
    geo_sink_flush_buffer(sink);
    geo_free(sink->allocator, sink->buf, sink->capacity);
    sink->buf = NULL;
    if (sink->failed || ferror(sink->file))
        return geo_fail(GEO_ERR_IO, "%s: write error: %s", sink->name, strerror(errno));
    return GEO_OK;
}

void geo_sink_uint(geo_sink *sink, uint64_t value)
{
    char tmp[24];
    int n = 0;
    do {
        tmp[n++] = (char)('0' + value % 10);
        value /= 10;
    } while (value);
    char *p = geo_sink_room(sink, (size_t)n);
    for (int i = 0; i < n; i++)
        p[i] = tmp[n - 1 - i];
    sink->used += (size_t)n;
}

void geo_sink_float(geo_sink *sink, float value)
{
    char *p = geo_sink_room(sink, GEO_FLOAT_TEXT_MAX);
    sink->used += (size_t)geo_format_float(p, value);
}

geo_status geo_read_whole_stream(FILE *in, const char *name, const geo_allocator *allocator, uint64_t limit,
                                 unsigned char **data, size_t *size, size_t *capacity)
{
    *data = NULL;
    *size = *capacity = 0;
    size_t cap = 1 << 16, n = 0;
    unsigned char *buf = geo_alloc(allocator, cap);
    if (!buf)
        return geo_fail_oom();
    for (;;) {
        n += fread(buf + n, 1, cap - n, in);
        if (n < cap) {
            if (ferror(in)) {
                int err = errno;
                geo_free(allocator, buf, cap);
                return geo_fail(GEO_ERR_IO, "%s: read failed: %s", name, strerror(err));
            }
            break;
        }
        if ((uint64_t)cap * 2 > limit) {
            geo_free(allocator, buf, cap);
            return geo_fail(GEO_ERR_LIMIT, "%s: file larger than the memory limit (%llu bytes)", name,
                            (unsigned long long)limit);
        }
        unsigned char *grown = geo_realloc(allocator, buf, cap, cap * 2);
        if (!grown) {
            geo_free(allocator, buf, cap);
            return geo_fail_oom();
        }
        buf = grown;
        cap *= 2;
    }
    *data = buf;
    *size = n;
    *capacity = cap;
    return GEO_OK;
}

geo_status geo_read_whole_file(const geo_allocator *allocator, const char *path, unsigned limit_gib,
                                     char **data, size_t *size, size_t *capacity)
{
    *data = NULL;
    *size = *capacity = 0;
    FILE *f = strcmp(path, "-") == 0 ? stdin : fopen(path, "rb");
    if (!f)
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    unsigned char *buf;
    geo_status s = geo_read_whole_stream(f, path, allocator, (uint64_t)limit_gib << 30, &buf, size, capacity);
    if (f != stdin)
        fclose(f);
    if (!s)
        *data = (char *)buf;
    return s;
}
