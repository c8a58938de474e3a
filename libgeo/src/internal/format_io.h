/* Shared machinery of the OFF, PLY and STL readers and writers: a buffered
 * byte source that knows how many bytes the input holds (so declared counts
 * can be checked before anything is allocated), a whitespace tokenizer with
 * line numbers for the text encodings, warnings, direct face appends, and a
 * buffered writer with fast number formatting. */
#ifndef GEO_INTERNAL_FORMAT_IO_H
#define GEO_INTERNAL_FORMAT_IO_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "geo/io.h"
#include "geo/mesh.h"
#include "internal/error.h"

#define GEO_DEFAULT_MEMORY_LIMIT (16ull << 30)

/* ---- reading ------------------------------------------------------------ */

typedef struct geo_source {
    FILE *file;
    const char *name;
    const geo_allocator *allocator;
    unsigned char *buf;
    size_t capacity;
    size_t pos, end;   /* unread bytes are buf[pos .. end) */
    uint64_t base;     /* input offset of buf[0] */
    uint64_t size;     /* bytes in the whole input */
    bool exhausted;    /* nothing more to read from `file` */
    bool read_error;
    uint64_t line;     /* text encodings: 1-based line of buf[pos] */
    uint64_t memory_limit;
} geo_source;

/* Reads the rest of a stream into a buffer from `allocator` (*capacity
 * bytes, the size to free it with), for the formats parsed from memory;
 * one that would need more than `limit` bytes fails with GEO_ERR_LIMIT
 * before growing further. */
geo_status geo_read_whole_stream(FILE *in, const char *name, const geo_allocator *allocator, uint64_t limit,
                                 unsigned char **data, size_t *size, size_t *capacity);

/* Reads a whole file (or stdin for "-") into a buffer from `allocator`, for
 * the small text formats parsed from memory (point lists, patch files); the
 * buffer is *capacity bytes, the size to free it with. Files above
 * `limit_gib` GiB fail with GEO_ERR_LIMIT before growing further. */
geo_status geo_read_whole_file(const geo_allocator *allocator, const char *path, unsigned limit_gib,
                                     char **data, size_t *size, size_t *capacity);

/* Determines the input size (fstat or seek for files and memory streams;
 * a pipe is read whole, within memory_limit) and prepares the buffer. */
geo_status geo_source_open(geo_source *src, FILE *in, const char *name, const geo_read_options *options);
void geo_source_close(geo_source *src);

/* Slow path of geo_source_need(): reads more input, compacting/growing the buffer. */
size_t geo_source_fill(geo_source *src, size_t count);

/* Makes `count` bytes available at src->buf + src->pos when the input has
 * them; returns how many are available (less than count only at the end). */
static inline size_t geo_source_need(geo_source *src, size_t count)
{
    size_t have = src->end - src->pos;
    return have >= count ? have : geo_source_fill(src, count);
}

static inline uint64_t geo_source_offset(const geo_source *src)
{
    return src->base + src->pos;
}

static inline uint64_t geo_source_remaining(const geo_source *src)
{
    uint64_t off = geo_source_offset(src);
    return src->size > off ? src->size - off : 0;
}

/* Error for input that ended early or could not be read. */
geo_status geo_source_truncated(const geo_source *src, const char *what);

/* Text tokens. A token is a maximal run of non-whitespace bytes. When
 * `comment` is non-zero, it starts a comment running to the end of the line.
 * geo_text_next() skips whitespace (and newlines only when cross_lines),
 * returning false at the end of the input or, without cross_lines, at the end
 * of the current line. The token stays valid until the next call. */
typedef struct geo_token {
    const char *text;
    size_t length;
    uint64_t line;
} geo_token;

bool geo_text_next(geo_source *src, bool cross_lines, char comment, geo_token *tok);
/* Reads one whole line (without its "\n" and a trailing "\r"); false at
 * the end of the input or when the line is longer than max_length. */
bool geo_text_line(geo_source *src, size_t max_length, const char **text, size_t *length);
/* Skips to just after the next newline (or the end of the input). */
void geo_text_skip_line(geo_source *src);
bool geo_token_is(const geo_token *tok, const char *word);            /* exact */
bool geo_token_is_nocase(const geo_token *tok, const char *word);     /* ASCII case-insensitive */
/* Whole-token number parses (the token must be nothing but the number). */
bool geo_token_float(const geo_token *tok, float *out);
bool geo_token_double(const geo_token *tok, double *out);
bool geo_token_int64(const geo_token *tok, int64_t *out);
/* True when the token is a whole decimal integer past int64 (so messages say
 * "out of range" rather than "expected"). */
bool geo_token_int_overflows(const geo_token *tok);
/* Fails with "name:line: expected EXPECTED, got 'token'" (or a message
 * saying the number is not finite / out of range when that is the cause). */
geo_status geo_token_fail(const geo_source *src, const geo_token *tok, const char *expected);
/* Quoted, truncated copy of a token for messages. */
const char *geo_token_quote(const geo_token *tok, char *buf, size_t size);

static inline uint64_t geo_sat_mul(uint64_t a, uint64_t b)
{
    return a && b > UINT64_MAX / a ? UINT64_MAX : a * b;
}

static inline uint64_t geo_sat_add(uint64_t a, uint64_t b)
{
    return a > UINT64_MAX - b ? UINT64_MAX : a + b;
}

/* ---- building ----------------------------------------------------------- */

void geo_read_warn(geo_read_stats *stats, const char *format, ...) GEO_PRINTF(2, 3);

/* Appends a face of `corners` corners and returns where to write its indices
 * (the caller validates them). Capacity grows geometrically. */
static inline geo_status geo_mesh_append_face_slot(geo_mesh *mesh, uint32_t corners, uint32_t **slot)
{
    uint64_t base = mesh->face_offsets[mesh->face_count];
    if (base + corners > mesh->index_capacity || mesh->face_count + 1u > mesh->face_capacity ||
        !mesh->indices) {
        if (base + corners > UINT32_MAX)
            return geo_fail(GEO_ERR_LIMIT, "mesh too large: more than 2^32 face corners");
        geo_status s = geo_mesh_reserve(mesh, mesh->vertex_count, mesh->face_count + 1u,
                                        (uint32_t)(base + corners));
        if (s)
            return s;
    }
    *slot = mesh->indices + base;
    mesh->face_offsets[mesh->face_count + 1] = (uint32_t)(base + corners);
    mesh->face_count++;
    return GEO_OK;
}

/* Sizes an empty mesh for `vertices` vertices (added, zeroed, colours
 * white) with the given attributes, and reserves room for the faces. */
geo_status geo_mesh_start(geo_mesh *mesh, uint64_t vertices, unsigned attributes, uint64_t faces,
                          uint64_t indices);

/* Checks counts declared by a header before anything is allocated for them:
 * the elements need at least `min_file_bytes` of the remaining input and
 * `memory_bytes` within the memory limit. `what` describes the declaration
 * ("1000000 vertices and 2000000 faces") and `where` locates it ("12" for a
 * line, "byte 84" for a binary offset). */
geo_status geo_check_declared(const geo_source *src, const char *where, const char *what,
                              uint64_t min_file_bytes, uint64_t memory_bytes);

/* ---- writing ------------------------------------------------------------ */

/* Writers refuse attributes a reader would reject (NaN, infinity). */
geo_status geo_check_attributes_finite(const geo_mesh *mesh, const geo_write_options *options, const char *path);

typedef struct geo_sink {
    FILE *file;
    const char *name;
    char *buf;
    size_t capacity, used;
    bool failed;
    const geo_allocator *allocator; /* of buf */
} geo_sink;

#define GEO_SINK_RESERVE 64 /* bytes a single put may write without checking */

/* The buffer comes from `allocator` (the written mesh's; NULL: the C library). */
geo_status geo_sink_open(geo_sink *sink, FILE *out, const char *path, const geo_allocator *allocator);
void geo_sink_flush_buffer(geo_sink *sink);
/* Flushes and frees; returns GEO_ERR_IO naming the file when any write failed. */
geo_status geo_sink_close(geo_sink *sink);

/* Makes room for `bytes` contiguous bytes at sink->buf + sink->used. */
static inline char *geo_sink_room(geo_sink *sink, size_t bytes)
{
    if (sink->capacity - sink->used < bytes)
        geo_sink_flush_buffer(sink);
    return sink->buf + sink->used;
}

static inline void geo_sink_bytes(geo_sink *sink, const void *data, size_t size)
{
    if (size > sink->capacity - sink->used) {
        geo_sink_flush_buffer(sink);
        if (size > sink->capacity) {
            if (fwrite(data, 1, size, sink->file) != size)
                sink->failed = true;
            return;
        }
    }
    memcpy(sink->buf + sink->used, data, size);
    sink->used += size;
}

static inline void geo_sink_str(geo_sink *sink, const char *s)
{
    geo_sink_bytes(sink, s, strlen(s));
}

static inline void geo_sink_char(geo_sink *sink, char c)
{
    *geo_sink_room(sink, 1) = c;
    sink->used++;
}

void geo_sink_uint(geo_sink *sink, uint64_t value);
/* Shortest round-trip decimal text of `value`. */
void geo_sink_float(geo_sink *sink, float value);

/* Little/big endian stores for the binary encodings. */
static inline void geo_store_u32(unsigned char *p, uint32_t v, bool big_endian)
{
    if (big_endian) {
        p[0] = (unsigned char)(v >> 24); p[1] = (unsigned char)(v >> 16);
        p[2] = (unsigned char)(v >> 8); p[3] = (unsigned char)v;
    } else {
        p[0] = (unsigned char)v; p[1] = (unsigned char)(v >> 8);
        p[2] = (unsigned char)(v >> 16); p[3] = (unsigned char)(v >> 24);
    }
}

static inline void geo_store_f32(unsigned char *p, float f, bool big_endian)
{
    uint32_t v;
    memcpy(&v, &f, 4);
    geo_store_u32(p, v, big_endian);
}

static inline uint32_t geo_load_u32(const unsigned char *p, bool big_endian)
{
    return big_endian ? ((uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3])
                      : ((uint32_t)p[3] << 24 | (uint32_t)p[2] << 16 | (uint32_t)p[1] << 8 | p[0]);
}

static inline float geo_load_f32(const unsigned char *p, bool big_endian)
{
    uint32_t v = geo_load_u32(p, big_endian);
    float f;
    memcpy(&f, &v, 4);
    return f;
}

#endif
