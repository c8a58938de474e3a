/* Stanford PLY: ASCII, binary little and big endian.
 *
 * The reader takes any element/property layout: from the "vertex" element it
 * keeps x y z, normals (nx ny nz / normal_x ...), texture coordinates (u v,
 * s t, texture_u texture_v, texture_s texture_t) and colours (red green blue
 * [alpha], r g b a, diffuse_red ...; integer types scaled to 0..1); from
 * "face" the vertex_indices / vertex_index list (any count and index type);
 * "tristrips" (-1 separated strips) become triangles. Every other element
 * and property is skipped, lists included. All declared counts are checked
 * against the bytes that follow the header before any allocation.
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/format_io.h"
#include "internal/formats.h"
#include "internal/growable.h"

typedef enum ply_type { T_NONE, T_I8, T_U8, T_I16, T_U16, T_I32, T_U32, T_F32, T_F64 } ply_type;

static const struct {
    const char *name;
    ply_type type;
} type_names[] = {
    {"char", T_I8},    {"int8", T_I8},     {"uchar", T_U8},    {"uint8", T_U8},   {"short", T_I16},
    {"int16", T_I16},  {"ushort", T_U16},  {"uint16", T_U16},  {"int", T_I32},    {"int32", T_I32},
    {"uint", T_U32},   {"uint32", T_U32},  {"float", T_F32},   {"float32", T_F32}, {"double", T_F64},
    {"float64", T_F64},
};

static const unsigned type_size[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};

/* Where a vertex property goes. */
enum { S_NONE, S_X, S_Y, S_Z, S_NX, S_NY, S_NZ, S_U, S_V, S_R, S_G, S_B, S_A, S_INDICES, S_COUNT };

static const struct {
    const char *name;
    int slot;
} vertex_names[] = {
    {"x", S_X},          {"y", S_Y},           {"z", S_Z},          {"nx", S_NX},
    {"ny", S_NY},        {"nz", S_NZ},         {"normal_x", S_NX},  {"normal_y", S_NY},
    {"normal_z", S_NZ},  {"u", S_U},           {"v", S_V},          {"s", S_U},
    {"t", S_V},          {"texture_u", S_U},   {"texture_v", S_V},  {"texture_s", S_U},
    {"texture_t", S_V},  {"red", S_R},         {"green", S_G},      {"blue", S_B},
    {"alpha", S_A},      {"r", S_R},           {"g", S_G},          {"b", S_B},
    {"a", S_A},          {"diffuse_red", S_R}, {"diffuse_green", S_G}, {"diffuse_blue", S_B},
    {"diffuse_alpha", S_A},
};

typedef struct ply_property {
    char name[64];
    ply_type type;       /* the scalar's type, or a list's item type */
    ply_type count_type; /* T_NONE for a scalar */
    int slot;
    uint32_t offset;     /* within a fixed-size record */
} ply_property;

enum { E_OTHER, E_VERTEX, E_FACE, E_STRIPS };

typedef struct ply_element {
    char name[64];
    uint64_t count;
    uint64_t line;
    int kind;
    ply_property *props;
    uint32_t prop_count;
    size_t prop_capacity;
    uint32_t fixed_size; /* sum of scalar sizes when there is no list */
    bool has_lists;
} ply_element;

typedef enum ply_encoding { PLY_ASCII, PLY_LE, PLY_BE } ply_encoding;

typedef struct ply_reader {
    geo_source src;
    geo_mesh *mesh;
    geo_read_stats *stats;
    const geo_allocator *allocator;
    ply_encoding encoding;
    ply_element *elements;
    uint32_t element_count;
    size_t element_capacity;
    uint64_t vertex_count; /* declared by the vertex element */
    uint32_t *scratch;     /* one list's indices */
    size_t scratch_capacity;
    uint32_t small_faces, skipped_face_props;
} ply_reader;

/* ---- header --------------------------------------------------------------- */

static bool split_words(const char *text, size_t length, const char **words, size_t *lens, int max, int *count)
{
    int n = 0;
    size_t i = 0;
    while (i < length) {
        while (i < length && (text[i] == ' ' || text[i] == '\t'))
            i++;
        if (i == length)
            break;
        size_t start = i;
        while (i < length && text[i] != ' ' && text[i] != '\t')
            i++;
        if (n == max)
            return false;
        words[n] = text + start;
        lens[n] = i - start;
        n++;
    }
    *count = n;
    return true;
}

static bool word_is(const char *w, size_t n, const char *s)
{
    return strlen(s) == n && memcmp(w, s, n) == 0;
}

static ply_type parse_type(const char *w, size_t n)
{
    for (size_t i = 0; i < sizeof type_names / sizeof type_names[0]; i++)
        if (word_is(w, n, type_names[i].name))
            return type_names[i].type;
    return T_NONE;
}

static geo_status header_fail(ply_reader *r, uint64_t line, const char *message, const char *w, size_t n)
{
    return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: %s%s%.*s%s", r->src.name, (unsigned long long)line, message,
                    w ? " '" : "", (int)(w ? (n > 60 ? 60 : n) : 0), w ? w : "", w ? "'" : "");
}

static geo_status add_element(ply_reader *r, const char *name, size_t n, uint64_t count, uint64_t line)
{
    if (!geo_grow(r->allocator, (void **)&r->elements, &r->element_capacity, (size_t)r->element_count + 1,
                  sizeof *r->elements, 8))
        return geo_fail_oom();
    ply_element *e = &r->elements[r->element_count++];
    memset(e, 0, sizeof *e);
    size_t k = n < sizeof e->name - 1 ? n : sizeof e->name - 1;
    memcpy(e->name, name, k);
    e->count = count;
    e->line = line;
    return GEO_OK;
}

static geo_status add_property(ply_reader *r, ply_element *e, const char *name, size_t n, ply_type type,
                               ply_type count_type)
{
    if (!geo_grow(r->allocator, (void **)&e->props, &e->prop_capacity, (size_t)e->prop_count + 1, sizeof *e->props, 8))
        return geo_fail_oom();
    ply_property *p = &e->props[e->prop_count++];
    memset(p, 0, sizeof *p);
    size_t k = n < sizeof p->name - 1 ? n : sizeof p->name - 1;
    memcpy(p->name, name, k);
    p->type = type;
    p->count_type = count_type;
    return GEO_OK;
}

static geo_status read_header(ply_reader *r)
{
    const char *text;
    size_t length;
    const size_t max_line = 1 << 16;
    if (!geo_text_line(&r->src, max_line, &text, &length) || length < 3 || memcmp(text, "ply", 3) != 0 ||
        strspn(text + 3, " \t") != length - 3)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:1: not a PLY file (missing 'ply' magic)", r->src.name);
    bool have_format = false;
    for (;;) {
        uint64_t line = r->src.line;
        if (!geo_text_line(&r->src, max_line, &text, &length))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: %s", r->src.name, (unsigned long long)line,
                            geo_source_remaining(&r->src) ? "header line longer than 64 KiB"
                                                          : "header ends without end_header");
        const char *w[8];
        size_t n[8];
        int count;
        if (!split_words(text, length, w, n, 8, &count)) {
            if (length >= 7 && (memcmp(text, "comment", 7) == 0 || memcmp(text, "obj_info", 7) == 0))
                continue;
            if (length >= 8 && (memcmp(text, "element ", 8) == 0 || memcmp(text, "property", 8) == 0))
                return header_fail(r, line, "malformed header line", NULL, 0);
            geo_read_warn(r->stats, "%s:%llu: unknown header line ignored", r->src.name, (unsigned long long)line);
            continue;
        }
        if (count == 0 || word_is(w[0], n[0], "comment") || word_is(w[0], n[0], "obj_info"))
            continue;
        if (word_is(w[0], n[0], "end_header"))
            break;
        if (word_is(w[0], n[0], "format")) {
            if (count < 2)
                return header_fail(r, line, "format line lacks the encoding", NULL, 0);
            if (word_is(w[1], n[1], "ascii"))
                r->encoding = PLY_ASCII;
            else if (word_is(w[1], n[1], "binary_little_endian"))
                r->encoding = PLY_LE;
            else if (word_is(w[1], n[1], "binary_big_endian"))
                r->encoding = PLY_BE;
            else
                return header_fail(r, line, "unknown PLY format", w[1], n[1]);
            have_format = true;
        } else if (word_is(w[0], n[0], "element")) {
            geo_token t = {w[count > 2 ? 2 : 0], n[count > 2 ? 2 : 0], line};
            int64_t c;
            if (count == 3 && geo_token_int_overflows(&t))
                return header_fail(r, line, "element count out of range (past a 64-bit integer):", w[2], n[2]);
            if (count != 3 || !geo_token_int64(&t, &c) || c < 0)
                return header_fail(r, line, "malformed element line", NULL, 0);
            geo_status s = add_element(r, w[1], n[1], (uint64_t)c, line);
            if (s)
                return s;
        } else if (word_is(w[0], n[0], "property")) {
            if (r->element_count == 0)
                return header_fail(r, line, "property before any element", NULL, 0);
            ply_element *e = &r->elements[r->element_count - 1];
            geo_status s;
            if (count >= 2 && word_is(w[1], n[1], "list")) {
                if (count != 5)
                    return header_fail(r, line, "malformed list property line", NULL, 0);
                ply_type ct = parse_type(w[2], n[2]), it = parse_type(w[3], n[3]);
                if (ct == T_NONE || ct == T_F32 || ct == T_F64)
                    return header_fail(r, line, "bad list count type", w[2], n[2]);
                if (it == T_NONE)
                    return header_fail(r, line, "unknown property type", w[3], n[3]);
                s = add_property(r, e, w[4], n[4], it, ct);
            } else {
                if (count != 3)
                    return header_fail(r, line, "malformed property line", NULL, 0);
                ply_type t = parse_type(w[1], n[1]);
                if (t == T_NONE)
                    return header_fail(r, line, "unknown property type", w[1], n[1]);
                s = add_property(r, e, w[2], n[2], t, T_NONE);
            }
            if (s)
                return s;
        } else {
            /* some exporters write comments without the keyword */
            geo_read_warn(r->stats, "%s:%llu: unknown header line ignored", r->src.name, (unsigned long long)line);
        }
    }
    if (!have_format)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: PLY header has no format line", r->src.name);
    return GEO_OK;
}

/* Assigns element kinds and property slots; checks the declared counts. */
static geo_status plan(ply_reader *r, unsigned *attributes, uint64_t *face_count)
{
    bool have_vertex = false, have_face = false, have_strips = false;
    uint64_t min_bytes = 0, faces = 0, strip_items = 0;
    *attributes = 0;
    for (uint32_t i = 0; i < r->element_count; i++) {
        ply_element *e = &r->elements[i];
        if (strcmp(e->name, "vertex") == 0 && !have_vertex) {
            e->kind = E_VERTEX;
            have_vertex = true;
        } else if (strcmp(e->name, "face") == 0 && !have_face) {
            e->kind = E_FACE;
            have_face = true;
        } else if (strcmp(e->name, "tristrips") == 0 && !have_strips) {
            e->kind = E_STRIPS;
            have_strips = true;
        } else {
            e->kind = E_OTHER;
        }
        bool seen[S_COUNT] = {false};
        uint64_t record_min = 0;
        for (uint32_t k = 0; k < e->prop_count; k++) {
            ply_property *p = &e->props[k];
            p->slot = S_NONE;
            p->offset = e->fixed_size;
            if (p->count_type != T_NONE) {
                e->has_lists = true;
                record_min += r->encoding == PLY_ASCII ? 2 : type_size[p->count_type];
                if ((e->kind == E_FACE || e->kind == E_STRIPS) && !seen[S_INDICES] &&
                    (strcmp(p->name, "vertex_indices") == 0 || strcmp(p->name, "vertex_index") == 0)) {
                    if (p->type == T_F32 || p->type == T_F64)
                        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: face indices must be integers", r->src.name,
                                        (unsigned long long)e->line);
                    p->slot = S_INDICES;
                    seen[S_INDICES] = true;
                } else if (e->kind == E_FACE) {
                    r->skipped_face_props++;
                }
                continue;
            }
            e->fixed_size += type_size[p->type];
            record_min += r->encoding == PLY_ASCII ? 2 : type_size[p->type];
            if (e->kind == E_VERTEX) {
                for (size_t j = 0; j < sizeof vertex_names / sizeof vertex_names[0]; j++)
                    if (strcmp(p->name, vertex_names[j].name) == 0 && !seen[vertex_names[j].slot]) {
                        p->slot = vertex_names[j].slot;
                        seen[p->slot] = true;
                        break;
                    }
            } else if (e->kind == E_FACE) {
                r->skipped_face_props++;
            }
        }
        if (e->kind == E_VERTEX) {
            if (!seen[S_X] || !seen[S_Y] || !seen[S_Z])
                return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: vertex element lacks an x, y or z property",
                                r->src.name, (unsigned long long)e->line);
            bool normals = seen[S_NX] && seen[S_NY] && seen[S_NZ];
            bool uvs = seen[S_U] && seen[S_V];
            bool colors = seen[S_R] && seen[S_G] && seen[S_B];
            for (uint32_t k = 0; k < e->prop_count; k++) {
                int s = e->props[k].slot;
                if ((!normals && s >= S_NX && s <= S_NZ) || (!uvs && (s == S_U || s == S_V)) ||
                    (!colors && s >= S_R && s <= S_A))
                    e->props[k].slot = S_NONE;
            }
            *attributes = (normals ? GEO_ATTR_NORMAL : 0u) | (uvs ? GEO_ATTR_UV : 0u) |
                          (colors ? GEO_ATTR_COLOR : 0u);
            r->vertex_count = e->count;
        } else if ((e->kind == E_FACE || e->kind == E_STRIPS) && !seen[S_INDICES]) {
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: %s element has no vertex_indices list", r->src.name,
                            (unsigned long long)e->line, e->name);
        }
        if (e->kind == E_FACE)
            faces = e->count;
        if (e->kind == E_STRIPS)
            strip_items = e->count;
        if (e->prop_count == 0)
            e->count = 0; /* records of nothing occupy no bytes */
        min_bytes = geo_sat_add(min_bytes, geo_sat_mul(e->count, record_min));
    }
    if (!have_vertex && r->element_count)
        geo_read_warn(r->stats, "%s: no vertex element", r->src.name);
    if (r->encoding == PLY_ASCII && min_bytes)
        min_bytes--; /* the last value needs no separator */
    char what[160];
    snprintf(what, sizeof what, "%llu vertices and %llu faces", (unsigned long long)r->vertex_count,
             (unsigned long long)(faces + strip_items));
    uint64_t vbytes = 12 + ((*attributes & GEO_ATTR_NORMAL) ? 12 : 0) + ((*attributes & GEO_ATTR_UV) ? 8 : 0) +
                      ((*attributes & GEO_ATTR_COLOR) ? 16 : 0);
    uint64_t memory = geo_sat_add(geo_sat_mul(r->vertex_count, vbytes), geo_sat_mul(faces, 16));
    geo_status s = geo_check_declared(&r->src, "header", what, min_bytes, memory);
    if (s)
        return s;
    *face_count = faces;
    return GEO_OK;
}

/* ---- values --------------------------------------------------------------- */

static inline double load_value(const unsigned char *p, ply_type t, bool big)
{
    switch (t) {
    case T_I8: return (int8_t)p[0];
    case T_U8: return p[0];
    case T_I16: {
        uint16_t v = big ? (uint16_t)(p[0] << 8 | p[1]) : (uint16_t)(p[1] << 8 | p[0]);
        return (int16_t)v;
    }
    case T_U16: return big ? (p[0] << 8 | p[1]) : (p[1] << 8 | p[0]);
    case T_I32: return (int32_t)geo_load_u32(p, big);
    case T_U32: return geo_load_u32(p, big);
    case T_F32: return geo_load_f32(p, big);
    case T_F64: {
        uint64_t v = 0;
        for (int i = 0; i < 8; i++)
            v = v << 8 | p[big ? i : 7 - i];
        double d;
        memcpy(&d, &v, 8);
        return d;
    }
    default: return 0;
    }
}

static inline int64_t load_integer(const unsigned char *p, ply_type t, bool big)
{
    switch (t) {
    case T_I8: return (int8_t)p[0];
    case T_U8: return p[0];
    case T_I16: return (int16_t)(uint16_t)(big ? (p[0] << 8 | p[1]) : (p[1] << 8 | p[0]));
    case T_U16: return big ? (p[0] << 8 | p[1]) : (p[1] << 8 | p[0]);
    case T_I32: return (int32_t)geo_load_u32(p, big);
    case T_U32: return geo_load_u32(p, big);
    default: return -1;
    }
}

/* Stores a vertex property value; v is the vertex index. */
static inline bool store_vertex_value(geo_mesh *m, uint32_t v, int slot, ply_type type, double value, float fvalue)
{
    if (type != T_F32 && !(fabs(value) <= FLT_MAX))
        return slot == S_NONE || slot == S_INDICES; /* a double beyond float range is not representable */
    float f = type == T_F32 ? fvalue : (float)value;
    switch (slot) {
    case S_X: case S_Y: case S_Z: m->positions[(size_t)v * 3 + (size_t)(slot - S_X)] = f; break;
    case S_NX: case S_NY: case S_NZ: m->normals[(size_t)v * 3 + (size_t)(slot - S_NX)] = f; break;
    case S_U: case S_V: m->uvs[(size_t)v * 2 + (size_t)(slot - S_U)] = f; break;
    case S_R: case S_G: case S_B: case S_A: {
        if (type == T_F32 || type == T_F64) {
            m->colors[(size_t)v * 4 + (size_t)(slot - S_R)] = f;
        } else {
            /* k / 255.0f exactly, so an 8-bit colour survives a round trip */
            float c = value < 0 ? 0.0f : (float)value;
            if (type == T_U8 || type == T_I8 || type == T_I32 || type == T_U32)
                c = c / 255.0f;
            else
                c = c / 65535.0f;
            m->colors[(size_t)v * 4 + (size_t)(slot - S_R)] = c > 1.0f ? 1.0f : c;
        }
        break;
    }
    default: return true;
    }
    return isfinite(f);
}

static geo_status non_finite(ply_reader *r, const char *where, uint64_t at, uint64_t v, const char *prop)
{
    return geo_fail(GEO_ERR_INVALID_DATA, "%s:%s%llu: vertex %llu: property '%s' is not a finite float", r->src.name,
                    where, (unsigned long long)at, (unsigned long long)v, prop);
}

static geo_status scratch_reserve(ply_reader *r, size_t n)
{
    if (!geo_grow(r->allocator, (void **)&r->scratch, &r->scratch_capacity, n, sizeof *r->scratch, 64))
        return geo_fail_oom();
    return GEO_OK;
}

/* Turns the list in r->scratch (n entries) into faces. Strip entries use
 * UINT32_MAX for the -1 restart marker. */
static geo_status emit_list(ply_reader *r, const ply_element *e, uint64_t n)
{
    geo_mesh *m = r->mesh;
    if (e->kind == E_FACE) {
        if (n < 3) {
            r->small_faces++;
            return GEO_OK;
        }
        uint32_t *slot = NULL;
        geo_status s = geo_mesh_append_face_slot(m, (uint32_t)n, &slot);
        if (!s)
            memcpy(slot, r->scratch, (size_t)n * 4);
        return s;
    }
    /* tristrips: consecutive triples, alternating winding, -1 restarts */
    uint64_t start = 0;
    for (uint64_t i = 0; i < n; i++) {
        if (r->scratch[i] == UINT32_MAX) {
            start = i + 1;
            continue;
        }
        if (i < start + 2)
            continue;
        uint32_t a = r->scratch[i - 2], b = r->scratch[i - 1], c = r->scratch[i];
        if (a == b || b == c || a == c)
            continue;
        if ((i - start) % 2) {
            uint32_t t = a;
            a = b;
            b = t;
        }
        uint32_t *slot = NULL;
        geo_status s = geo_mesh_append_face_slot(m, 3, &slot);
        if (s)
            return s;
        slot[0] = a;
        slot[1] = b;
        slot[2] = c;
    }
    return GEO_OK;
}

static geo_status bad_index(ply_reader *r, const char *where, uint64_t at, uint64_t record, int64_t index)
{
    return geo_fail(GEO_ERR_INVALID_DATA, "%s:%s%llu: face %llu: vertex index %lld out of range (%llu vertices)",
                    r->src.name, where, (unsigned long long)at, (unsigned long long)record, (long long)index,
                    (unsigned long long)r->vertex_count);
}

/* ---- binary --------------------------------------------------------------- */

static geo_status read_binary_element(ply_reader *r, const ply_element *e)
{
    geo_source *src = &r->src;
    bool big = r->encoding == PLY_BE;
    geo_mesh *m = r->mesh;
    if (!e->has_lists) {
        size_t rec = e->fixed_size;
        if (rec == 0 || e->count == 0)
            return GEO_OK;
        size_t per_batch = ((size_t)1 << 20) / rec + 1;
        uint64_t done = 0;
        while (done < e->count) {
            uint64_t left = e->count - done;
            size_t batch = left < per_batch ? (size_t)left : per_batch;
            if (geo_source_need(src, batch * rec) < batch * rec) {
                src->pos = src->end;
                return geo_source_truncated(src, e->name);
            }
            const unsigned char *p = src->buf + src->pos;
            if (e->kind == E_VERTEX) {
                for (size_t i = 0; i < batch; i++, p += rec) {
                    uint32_t v = (uint32_t)(done + i);
                    for (uint32_t k = 0; k < e->prop_count; k++) {
                        const ply_property *q = &e->props[k];
                        if (q->slot == S_NONE)
                            continue;
                        double d = load_value(p + q->offset, q->type, big);
                        float f = q->type == T_F32 ? geo_load_f32(p + q->offset, big) : 0.0f;
                        if (!store_vertex_value(m, v, q->slot, q->type, d, f))
                            return non_finite(r, " byte ", geo_source_offset(src) + (uint64_t)(p - (src->buf + src->pos)),
                                              v, q->name);
                    }
                }
            }
            src->pos += batch * rec;
            done += batch;
        }
        return GEO_OK;
    }
    for (uint64_t rec = 0; rec < e->count; rec++) {
        uint64_t at = geo_source_offset(src);
        for (uint32_t k = 0; k < e->prop_count; k++) {
            const ply_property *q = &e->props[k];
            if (q->count_type == T_NONE) {
                size_t sz = type_size[q->type];
                if (geo_source_need(src, sz) < sz)
                    return geo_source_truncated(src, e->name);
                if (q->slot != S_NONE) {
                    const unsigned char *p = src->buf + src->pos;
                    double d = load_value(p, q->type, big);
                    float f = q->type == T_F32 ? geo_load_f32(p, big) : 0.0f;
                    if (!store_vertex_value(m, (uint32_t)rec, q->slot, q->type, d, f))
                        return non_finite(r, " byte ", at, rec, q->name);
                }
                src->pos += sz;
                continue;
            }
            size_t csz = type_size[q->count_type], isz = type_size[q->type];
            if (geo_source_need(src, csz) < csz)
                return geo_source_truncated(src, e->name);
            int64_t n = load_integer(src->buf + src->pos, q->count_type, big);
            src->pos += csz;
            if (n < 0 || (uint64_t)n * isz > geo_source_remaining(src))
                return geo_fail(GEO_ERR_INVALID_DATA,
                                "%s: byte %llu: %s %llu: list '%s' has %lld entries, more than the file holds",
                                src->name, (unsigned long long)at, e->name, (unsigned long long)rec, q->name,
                                (long long)n);
            size_t bytes = (size_t)n * isz;
            if (geo_source_need(src, bytes) < bytes)
                return geo_source_truncated(src, e->name);
            if (q->slot == S_INDICES) {
                geo_status s = scratch_reserve(r, (size_t)n);
                if (s)
                    return s;
                const unsigned char *p = src->buf + src->pos;
                for (int64_t i = 0; i < n; i++, p += isz) {
                    int64_t index = load_integer(p, q->type, big);
                    if (e->kind == E_STRIPS && (index == -1 || (q->type == T_U32 && index == UINT32_MAX))) {
                        r->scratch[i] = UINT32_MAX;
                        continue;
                    }
                    if (index < 0 || (uint64_t)index >= r->vertex_count)
                        return bad_index(r, " byte ", at, rec, index);
                    r->scratch[i] = (uint32_t)index;
                }
                src->pos += bytes;
                if ((s = emit_list(r, e, (uint64_t)n)))
                    return s;
            } else {
                src->pos += bytes;
            }
        }
    }
    return GEO_OK;
}

/* ---- ASCII ---------------------------------------------------------------- */

static geo_status ascii_value(ply_reader *r, const ply_element *e, uint64_t rec, uint32_t got, bool first,
                              geo_token *tok)
{
    if (!geo_text_next(&r->src, first, 0, tok)) {
        if (first)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: file ends before %s %llu of %llu", r->src.name,
                            (unsigned long long)r->src.line, e->name, (unsigned long long)rec,
                            (unsigned long long)e->count);
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: %s %llu has only %u values (its properties need more)",
                        r->src.name, (unsigned long long)r->src.line, e->name, (unsigned long long)rec, got);
    }
    return GEO_OK;
}

static geo_status ascii_integer(ply_reader *r, const geo_token *tok, ply_type type, const char *what, int64_t *out)
{
    static const int64_t lo[] = {0, -128, 0, -32768, 0, INT32_MIN, 0};
    static const int64_t hi[] = {0, 127, 255, 32767, 65535, INT32_MAX, UINT32_MAX};
    if (!geo_token_int64(tok, out) || *out < lo[type] || *out > hi[type])
        return geo_token_fail(&r->src, tok, what);
    return GEO_OK;
}

static geo_status read_ascii_element(ply_reader *r, const ply_element *e)
{
    geo_token tok;
    geo_status s;
    for (uint64_t rec = 0; rec < e->count; rec++) {
        uint32_t got = 0;
        for (uint32_t k = 0; k < e->prop_count; k++) {
            const ply_property *q = &e->props[k];
            if ((s = ascii_value(r, e, rec, got, got == 0, &tok)))
                return s;
            got++;
            if (q->count_type == T_NONE) {
                double d = 0;
                float f = 0;
                if (q->type == T_F32) {
                    if (!geo_token_float(&tok, &f))
                        return geo_token_fail(&r->src, &tok, q->name);
                } else if (q->type == T_F64) {
                    if (!geo_token_double(&tok, &d))
                        return geo_token_fail(&r->src, &tok, q->name);
                } else {
                    int64_t i;
                    if ((s = ascii_integer(r, &tok, q->type, q->name, &i)))
                        return s;
                    d = (double)i;
                }
                if (q->slot != S_NONE && !store_vertex_value(r->mesh, (uint32_t)rec, q->slot, q->type, d, f))
                    return non_finite(r, "", tok.line, rec, q->name);
                continue;
            }
            int64_t n;
            if ((s = ascii_integer(r, &tok, q->count_type, "list count", &n)))
                return s;
            if ((uint64_t)n > geo_source_remaining(&r->src) / 2 + 1)
                return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: list '%s' has %lld entries, more than the file holds",
                                r->src.name, (unsigned long long)tok.line, q->name, (long long)n);
            if (q->slot == S_INDICES && (s = scratch_reserve(r, (size_t)n)))
                return s;
            for (int64_t i = 0; i < n; i++) {
                if ((s = ascii_value(r, e, rec, got, false, &tok)))
                    return s;
                got++;
                if (q->slot == S_INDICES) {
                    int64_t index;
                    if (!geo_token_int64(&tok, &index))
                        return geo_token_fail(&r->src, &tok, "vertex index");
                    if (index == -1 && e->kind == E_STRIPS) {
                        r->scratch[i] = UINT32_MAX;
                        continue;
                    }
                    if (index < 0 || (uint64_t)index >= r->vertex_count)
                        return bad_index(r, "", tok.line, rec, index);
                    r->scratch[i] = (uint32_t)index;
                } else if (q->type == T_F32 || q->type == T_F64) {
                    double d;
                    if (!geo_token_double(&tok, &d))
                        return geo_token_fail(&r->src, &tok, q->name);
                } else {
                    int64_t v;
                    if ((s = ascii_integer(r, &tok, q->type, q->name, &v)))
                        return s;
                }
            }
            if (q->slot == S_INDICES && (s = emit_list(r, e, (uint64_t)n)))
                return s;
        }
        if (geo_text_next(&r->src, false, 0, &tok))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: %s %llu has more values than its %u properties",
                            r->src.name, (unsigned long long)tok.line, e->name, (unsigned long long)rec,
                            e->prop_count);
    }
    return GEO_OK;
}

geo_status geo_ply_read_stream(FILE *in, const char *name, const geo_read_options *options, geo_mesh *mesh,
                               geo_read_stats *stats)
{
    ply_reader r;
    memset(&r, 0, sizeof r);
    geo_status s = geo_source_open(&r.src, in, name, options);
    if (s)
        return s;
    r.mesh = mesh;
    r.stats = stats;
    r.allocator = r.src.allocator;
    unsigned attributes = 0;
    uint64_t faces = 0;
    s = read_header(&r);
    if (!s)
        s = plan(&r, &attributes, &faces);
    if (!s)
        s = geo_mesh_start(mesh, r.vertex_count, attributes, faces, faces * 3);
    for (uint32_t i = 0; !s && i < r.element_count; i++) {
        const ply_element *e = &r.elements[i];
        s = r.encoding == PLY_ASCII ? read_ascii_element(&r, e) : read_binary_element(&r, e);
    }
    if (!s && r.small_faces)
        geo_read_warn(stats, "%s: %u faces with fewer than 3 corners skipped", name, r.small_faces);
    if (!s && r.skipped_face_props)
        geo_read_warn(stats, "%s: %u per-face properties ignored (a mesh keeps per-vertex attributes only)", name,
                      r.skipped_face_props);
    if (!s && r.encoding != PLY_ASCII && geo_source_need(&r.src, 1) > 0)
        geo_read_warn(stats, "%s: %llu bytes after the last element ignored", name,
                      (unsigned long long)geo_source_remaining(&r.src));
    if (stats) {
        stats->bytes = geo_source_offset(&r.src);
        stats->lines = r.encoding == PLY_ASCII ? r.src.line : 0;
        stats->positions = mesh->vertex_count;
        stats->normals = mesh->normals ? mesh->vertex_count : 0;
        stats->texcoords = mesh->uvs ? mesh->vertex_count : 0;
        stats->faces = mesh->face_count;
    }
    for (uint32_t i = 0; i < r.element_count; i++)
        geo_free(r.allocator, r.elements[i].props, r.elements[i].prop_capacity * sizeof(ply_property));
    geo_free(r.allocator, r.elements, r.element_capacity * sizeof(ply_element));
    geo_free(r.allocator, r.scratch, r.scratch_capacity * 4);
    geo_source_close(&r.src);
    return s;
}

/* ---- writing -------------------------------------------------------------- */

/* True when every colour is k/255 for an integer k, so uchar is exact. */
static bool colors_are_bytes(const geo_mesh *m)
{
    for (size_t i = 0; i < (size_t)m->vertex_count * 4; i++) {
        float c = m->colors[i];
        if (!(c >= 0.0f && c <= 1.0f))
            return false;
        float k = (float)(int)(c * 255.0f + 0.5f);
        if (k / 255.0f != c)
            return false;
    }
    return true;
}

geo_status geo_ply_write_stream(FILE *out, const char *path, const geo_mesh *mesh, const geo_write_options *options)
{
    geo_status check = geo_check_attributes_finite(mesh, options, path);
    if (check)
        return check;
    bool normals = mesh->normals && !options->no_normals;
    bool colors = mesh->colors && !options->no_colors;
    bool uvs = mesh->uvs && !options->no_uvs;
    bool byte_colors = colors && colors_are_bytes(mesh);
    bool binary = options->binary, big = options->big_endian;
    uint32_t max_corners = 0;
    for (uint32_t f = 0; f < mesh->face_count; f++) {
        uint32_t n = geo_mesh_face_size(mesh, f);
        max_corners = n > max_corners ? n : max_corners;
    }
    bool byte_counts = max_corners <= 255;
    bool signed_indices = mesh->vertex_count <= (uint32_t)INT32_MAX;

    geo_sink sink;
    geo_status s = geo_sink_open(&sink, out, path, mesh->allocator);
    if (s)
        return s;
    geo_sink_str(&sink, "ply\nformat ");
    geo_sink_str(&sink, !binary ? "ascii" : big ? "binary_big_endian" : "binary_little_endian");
    geo_sink_str(&sink, " 1.0\ncomment libgeo " GEO_VERSION_STRING "\nelement vertex ");
    geo_sink_uint(&sink, mesh->vertex_count);
    geo_sink_str(&sink, "\nproperty float x\nproperty float y\nproperty float z\n");
    if (normals)
        geo_sink_str(&sink, "property float nx\nproperty float ny\nproperty float nz\n");
    if (uvs)
        geo_sink_str(&sink, "property float s\nproperty float t\n");
    if (colors)
        geo_sink_str(&sink, byte_colors ? "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                                          "property uchar alpha\n"
                                        : "property float red\nproperty float green\nproperty float blue\n"
                                          "property float alpha\n");
    geo_sink_str(&sink, "element face ");
    geo_sink_uint(&sink, mesh->face_count);
    geo_sink_str(&sink, "\nproperty list ");
    geo_sink_str(&sink, byte_counts ? "uchar " : "uint ");
    geo_sink_str(&sink, signed_indices ? "int" : "uint");
    geo_sink_str(&sink, " vertex_indices\nend_header\n");

    size_t record = 12 + (normals ? 12 : 0) + (uvs ? 8 : 0) + (colors ? (byte_colors ? 4 : 16) : 0);
    for (uint32_t v = 0; v < mesh->vertex_count; v++) {
        float vals[12];
        int n = 0;
        memcpy(vals, mesh->positions + (size_t)v * 3, 12);
        n = 3;
        if (normals) {
            memcpy(vals + n, mesh->normals + (size_t)v * 3, 12);
            n += 3;
        }
        if (uvs) {
            memcpy(vals + n, mesh->uvs + (size_t)v * 2, 8);
            n += 2;
        }
        const float *c = colors ? mesh->colors + (size_t)v * 4 : NULL;
        if (binary) {
            unsigned char *p = (unsigned char *)geo_sink_room(&sink, record);
            for (int i = 0; i < n; i++)
                geo_store_f32(p + 4 * i, vals[i], big);
            p += 4 * n;
            if (c) {
                for (int i = 0; i < 4; i++) {
                    if (byte_colors)
                        p[i] = (unsigned char)(int)(c[i] * 255.0f + 0.5f);
                    else
                        geo_store_f32(p + 4 * i, c[i], big);
                }
            }
            sink.used += record;
        } else {
            for (int i = 0; i < n; i++) {
                if (i)
                    geo_sink_char(&sink, ' ');
                geo_sink_float(&sink, vals[i]);
            }
            if (c)
                for (int i = 0; i < 4; i++) {
                    geo_sink_char(&sink, ' ');
                    if (byte_colors)
                        geo_sink_uint(&sink, (uint64_t)(int)(c[i] * 255.0f + 0.5f));
                    else
                        geo_sink_float(&sink, c[i]);
                }
            geo_sink_char(&sink, '\n');
        }
    }
    for (uint32_t f = 0; f < mesh->face_count; f++) {
        uint32_t n = geo_mesh_face_size(mesh, f);
        const uint32_t *idx = geo_mesh_face(mesh, f);
        if (binary) {
            unsigned char head[4];
            if (byte_counts)
                head[0] = (unsigned char)n;
            else
                geo_store_u32(head, n, big);
            geo_sink_bytes(&sink, head, byte_counts ? 1 : 4);
            for (uint32_t i = 0; i < n; i++) {
                unsigned char *p = (unsigned char *)geo_sink_room(&sink, 4);
                geo_store_u32(p, idx[i], big);
                sink.used += 4;
            }
        } else {
            geo_sink_uint(&sink, n);
            for (uint32_t i = 0; i < n; i++) {
                geo_sink_char(&sink, ' ');
                geo_sink_uint(&sink, idx[i]);
            }
            geo_sink_char(&sink, '\n');
        }
    }
    return geo_sink_close(&sink);
}
