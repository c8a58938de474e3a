/* Object File Format (Geomview OFF and its [ST][C][N][4][n]OFF variants,
 * text and BINARY).
 *
 * Vertex lines carry, in this order, the coordinates (4 with a homogeneous w
 * for 4OFF, Ndim for nOFF), a normal (N), a colour (C: RGB or RGBA, floats
 * 0..1 or integers 0..255) and a texture coordinate (ST). Face lines are a
 * corner count, the indices and an optional colour spec, which has no place
 * in a per-vertex mesh and is dropped with a warning.
 */
#include <math.h>
#include <stdlib.h>

#include "internal/error.h"
#include "internal/format_io.h"
#include "internal/formats.h"

#define OFF_MAX_VALUES 32 /* values kept from one vertex line */

typedef struct off_layout {
    bool texcoords, colors, normals, homogeneous, ndim, binary;
    uint32_t dim;
} off_layout;

/* Values a vertex needs at least (a colour may add an alpha). */
static uint32_t off_vertex_values(const off_layout *l)
{
    return l->dim + (l->homogeneous ? 1u : 0u) + (l->normals ? 3u : 0u) + (l->colors ? 3u : 0u) +
           (l->texcoords ? 2u : 0u);
}

/* "STCN4nOFF" → flags; false when the word is not an OFF keyword. */
static bool parse_keyword(const geo_token *tok, off_layout *l)
{
    const char *p = tok->text, *end = p + tok->length;
    if (end - p >= 2 && p[0] == 'S' && p[1] == 'T') {
        l->texcoords = true;
        p += 2;
    }
    if (p < end && *p == 'C') {
        l->colors = true;
        p++;
    }
    if (p < end && *p == 'N') {
        l->normals = true;
        p++;
    }
    if (p < end && *p == '4') {
        l->homogeneous = true;
        p++;
    }
    if (p < end && *p == 'n') {
        l->ndim = true;
        p++;
    }
    return end - p == 3 && memcmp(p, "OFF", 3) == 0;
}

/* "name:LINE" for text, "name: byte OFFSET" for binary OFF (which has no
 * lines: a "name:0:" would point nowhere). */
static const char *location(char *buf, size_t size, const geo_source *src, bool binary, uint64_t at)
{
    snprintf(buf, size, binary ? "%s: byte %llu" : "%s:%llu", src->name, (unsigned long long)at);
    return buf;
}

/* `at`: the vertex's line (text) or byte offset (binary). */
static geo_status store_vertex(geo_source *src, const off_layout *l, geo_mesh *mesh, uint32_t v,
                               const float *vals, uint32_t count, uint64_t at, geo_read_stats *stats,
                               uint32_t *extra_warnings)
{
    char where[4200];
    uint32_t need = off_vertex_values(l);
    uint32_t k = 0;
    float *pos = mesh->positions + (size_t)v * 3;
    for (uint32_t i = 0; i < 3; i++)
        pos[i] = i < l->dim ? vals[i] : 0.0f;
    k = l->dim;
    if (l->homogeneous) {
        float w = vals[k++];
        if (w == 0.0f)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: vertex %u has homogeneous coordinate w = 0",
                            location(where, sizeof where, src, l->binary, at), v);
        for (uint32_t i = 0; i < 3; i++)
            pos[i] /= w;
        if (!isfinite(pos[0]) || !isfinite(pos[1]) || !isfinite(pos[2]))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: vertex %u: x/w overflows",
                            location(where, sizeof where, src, l->binary, at), v);
    }
    if (l->normals) {
        memcpy(mesh->normals + (size_t)v * 3, vals + k, 12);
        k += 3;
    }
    uint32_t extra = count - need;
    if (l->colors) {
        uint32_t channels = extra >= 1 ? 4 : 3;
        float c[4] = {0, 0, 0, 1};
        bool bytes = false;
        for (uint32_t i = 0; i < channels; i++) {
            c[i] = vals[k + i];
            if (c[i] > 1.0f)
                bytes = true;
        }
        for (uint32_t i = 0; i < channels; i++) {
            float x = bytes ? c[i] / 255.0f : c[i];
            c[i] = x < 0.0f ? 0.0f : x > 1.0f ? 1.0f : x;
        }
        memcpy(mesh->colors + (size_t)v * 4, c, 16);
        k += channels;
        if (extra >= 1)
            extra--;
    }
    if (l->texcoords) {
        memcpy(mesh->uvs + (size_t)v * 2, vals + k, 8);
        k += 2;
    }
    if (extra > 0 && (*extra_warnings)++ == 0)
        geo_read_warn(stats, "%s: extra values after vertex %u ignored",
                      location(where, sizeof where, src, l->binary, at), v);
    return GEO_OK;
}

static geo_status check_index(geo_source *src, int64_t index, uint32_t face, uint64_t vertices, uint64_t line)
{
    if (index < 0 || (uint64_t)index >= vertices)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: face %u: vertex index %lld out of range (%llu vertices)",
                        src->name, (unsigned long long)line, face, (long long)index,
                        (unsigned long long)vertices);
    return GEO_OK;
}

static geo_status read_text_body(geo_source *src, const off_layout *l, uint64_t nv, uint64_t nf,
                                 uint64_t header_line, geo_mesh *mesh, geo_read_stats *stats)
{
    uint32_t need = off_vertex_values(l);
    char where[32];
    snprintf(where, sizeof where, "%llu", (unsigned long long)header_line);
    char what[96];
    snprintf(what, sizeof what, "%llu vertices and %llu faces", (unsigned long long)nv, (unsigned long long)nf);
    /* each value takes a character and a separator */
    uint64_t values = geo_sat_add(geo_sat_mul(nv, need), nf);
    uint64_t min_bytes = values ? geo_sat_mul(values, 2) - 1 : 0;
    uint64_t vbytes = 12 + (l->normals ? 12 : 0) + (l->colors ? 16 : 0) + (l->texcoords ? 8 : 0);
    uint64_t memory = geo_sat_add(geo_sat_mul(nv, vbytes), geo_sat_mul(nf, 16));
    geo_status s = geo_check_declared(src, where, what, min_bytes, memory);
    if (s)
        return s;
    unsigned attrs = (l->normals ? GEO_ATTR_NORMAL : 0u) | (l->colors ? GEO_ATTR_COLOR : 0u) |
                     (l->texcoords ? GEO_ATTR_UV : 0u);
    s = geo_mesh_start(mesh, nv, attrs, nf, nf * 3);
    if (s)
        return s;

    float vals[OFF_MAX_VALUES];
    geo_token tok;
    uint32_t extra_warnings = 0;
    for (uint32_t v = 0; v < nv; v++) {
        uint32_t count = 0;
        while (count < need) {
            if (!geo_text_next(src, true, '#', &tok))
                return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: file ends in vertex %u of %llu", src->name,
                                (unsigned long long)src->line, v, (unsigned long long)nv);
            if (!geo_token_float(&tok, &vals[count]))
                return geo_token_fail(src, &tok, "vertex coordinate");
            count++;
        }
        uint64_t line = tok.line;
        while (geo_text_next(src, false, '#', &tok)) {
            float x;
            if (!geo_token_float(&tok, &x))
                return geo_token_fail(src, &tok, "vertex value");
            if (count < OFF_MAX_VALUES)
                vals[count++] = x;
        }
        s = store_vertex(src, l, mesh, v, vals, count, line, stats, &extra_warnings);
        if (s)
            return s;
    }

    uint32_t coloured_faces = 0, small_faces = 0;
    uint64_t first_colour_line = 0;
    for (uint32_t f = 0; f < nf; f++) {
        if (!geo_text_next(src, true, '#', &tok))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: file ends in face %u of %llu", src->name,
                            (unsigned long long)src->line, f, (unsigned long long)nf);
        int64_t n;
        if (!geo_token_int64(&tok, &n) || n < 0)
            return geo_token_fail(src, &tok, "face corner count");
        if ((uint64_t)n > geo_source_remaining(src) / 2 + 1)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: face %u declares %lld corners, more than the file holds",
                            src->name, (unsigned long long)tok.line, f, (long long)n);
        uint32_t *slot = NULL;
        if (n >= 3) {
            s = geo_mesh_append_face_slot(mesh, (uint32_t)n, &slot);
            if (s)
                return s;
        } else {
            small_faces++;
        }
        for (int64_t i = 0; i < n; i++) {
            if (!geo_text_next(src, true, '#', &tok))
                return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: file ends in face %u of %llu", src->name,
                                (unsigned long long)src->line, f, (unsigned long long)nf);
            int64_t index;
            if (!geo_token_int64(&tok, &index))
                return geo_token_fail(src, &tok, "vertex index");
            s = check_index(src, index, f, nv, tok.line);
            if (s)
                return s;
            if (slot)
                slot[i] = (uint32_t)index;
        }
        if (geo_text_next(src, false, '#', &tok)) {
            if (coloured_faces++ == 0)
                first_colour_line = tok.line;
            geo_text_skip_line(src);
        }
    }
    if (coloured_faces)
        geo_read_warn(stats, "%s:%llu: per-face colours of %u faces ignored", src->name,
                      (unsigned long long)first_colour_line, coloured_faces);
    if (small_faces)
        geo_read_warn(stats, "%s: %u faces with fewer than 3 corners skipped", src->name, small_faces);
    return GEO_OK;
}

static geo_status need_bytes(geo_source *src, size_t n, const char *what)
{
    if (geo_source_need(src, n) < n)
        return geo_source_truncated(src, what);
    return GEO_OK;
}

static int32_t take_i32(geo_source *src)
{
    int32_t v = (int32_t)geo_load_u32(src->buf + src->pos, true);
    src->pos += 4;
    return v;
}

/* Geomview's binary OFF: big-endian int32 counts and float32 values. */
static geo_status read_binary_body(geo_source *src, off_layout *l, geo_mesh *mesh, geo_read_stats *stats)
{
    geo_status s;
    if (l->ndim) {
        if ((s = need_bytes(src, 4, "the dimension")))
            return s;
        int32_t dim = take_i32(src);
        if (dim < 1 || dim > 16)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: byte %llu: unsupported dimension %d", src->name,
                            (unsigned long long)geo_source_offset(src) - 4, dim);
        l->dim = (uint32_t)dim;
    }
    if ((s = need_bytes(src, 12, "the counts")))
        return s;
    uint64_t counts_at = geo_source_offset(src);
    int32_t nv = take_i32(src), nf = take_i32(src);
    take_i32(src); /* edges: unused */
    if (nv < 0 || nf < 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: byte %llu: negative vertex or face count", src->name,
                        (unsigned long long)counts_at);
    /* binary colours are always RGBA */
    uint32_t need = off_vertex_values(l) + (l->colors ? 1u : 0u);
    char where[40], what[96];
    snprintf(where, sizeof where, " byte %llu", (unsigned long long)counts_at);
    snprintf(what, sizeof what, "%d vertices and %d faces", nv, nf);
    uint64_t vbytes = 12 + (l->normals ? 12 : 0) + (l->colors ? 16 : 0) + (l->texcoords ? 8 : 0);
    s = geo_check_declared(src, where, what, (uint64_t)nv * need * 4 + (uint64_t)nf * 8,
                           (uint64_t)nv * vbytes + (uint64_t)nf * 16);
    if (s)
        return s;
    unsigned attrs = (l->normals ? GEO_ATTR_NORMAL : 0u) | (l->colors ? GEO_ATTR_COLOR : 0u) |
                     (l->texcoords ? GEO_ATTR_UV : 0u);
    if ((s = geo_mesh_start(mesh, (uint64_t)nv, attrs, (uint64_t)nf, (uint64_t)nf * 3)))
        return s;
    float vals[OFF_MAX_VALUES];
    uint32_t extra_warnings = 0;
    for (int32_t v = 0; v < nv; v++) {
        uint64_t at = geo_source_offset(src);
        if ((s = need_bytes(src, (size_t)need * 4, "a vertex")))
            return s;
        for (uint32_t i = 0; i < need; i++) {
            vals[i] = geo_load_f32(src->buf + src->pos, true);
            src->pos += 4;
            if (!isfinite(vals[i]))
                return geo_fail(GEO_ERR_INVALID_DATA, "%s: byte %llu: vertex %d has a non-finite value",
                                src->name, (unsigned long long)at, v);
        }
        if ((s = store_vertex(src, l, mesh, (uint32_t)v, vals, need, at, stats, &extra_warnings)))
            return s;
    }
    uint32_t coloured = 0;
    for (int32_t f = 0; f < nf; f++) {
        uint64_t at = geo_source_offset(src);
        if ((s = need_bytes(src, 4, "a face")))
            return s;
        int32_t n = take_i32(src);
        if (n < 0)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: byte %llu: face %d has a negative corner count %d",
                            src->name, (unsigned long long)at, f, n);
        if ((uint64_t)n * 4 + 4 > geo_source_remaining(src))
            return geo_source_truncated(src, "a face");
        if ((s = need_bytes(src, (size_t)n * 4 + 4, "a face")))
            return s;
        uint32_t *slot = NULL;
        if (n >= 3 && (s = geo_mesh_append_face_slot(mesh, (uint32_t)n, &slot)))
            return s;
        for (int32_t i = 0; i < n; i++) {
            int32_t index = take_i32(src);
            if (index < 0 || index >= nv)
                return geo_fail(GEO_ERR_INVALID_DATA,
                                "%s: byte %llu: face %d: vertex index %d out of range (%d vertices)", src->name,
                                (unsigned long long)at, f, index, nv);
            if (slot)
                slot[i] = (uint32_t)index;
        }
        int32_t ncolor = take_i32(src);
        if (ncolor < 0 || ncolor > 4)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: byte %llu: face %d has an invalid colour size %d",
                            src->name, (unsigned long long)at, f, ncolor);
        if (ncolor) {
            coloured++;
            if ((s = need_bytes(src, (size_t)ncolor * 4, "a face colour")))
                return s;
            src->pos += (size_t)ncolor * 4;
        }
    }
    if (coloured)
        geo_read_warn(stats, "%s: per-face colours of %u faces ignored", src->name, coloured);
    return GEO_OK;
}

geo_status geo_off_read_stream(FILE *in, const char *name, const geo_read_options *options, geo_mesh *mesh,
                               geo_read_stats *stats)
{
    geo_source src;
    geo_status s = geo_source_open(&src, in, name, options);
    if (s)
        return s;
    if (geo_source_need(&src, 3) >= 3 && memcmp(src.buf, "\xEF\xBB\xBF", 3) == 0)
        src.pos += 3;

    off_layout layout = {0};
    layout.dim = 3;
    geo_token tok;
    bool have_count_token = false;
    if (!geo_text_next(&src, true, '#', &tok)) {
        s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: empty file (expected an OFF header)", name,
                     (unsigned long long)src.line);
        goto done;
    }
    if (!parse_keyword(&tok, &layout)) {
        int64_t probe;
        if (!geo_token_int64(&tok, &probe)) {
            if (geo_token_int_overflows(&tok)) {
                s = geo_token_fail(&src, &tok, "vertex count");
                goto done;
            }
            char q[48];
            s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: not an OFF file (header %s)", name,
                         (unsigned long long)tok.line, geo_token_quote(&tok, q, sizeof q));
            goto done;
        }
        have_count_token = true; /* the keyword is optional: counts come first */
    } else if (geo_text_next(&src, false, '#', &tok)) {
        if (geo_token_is(&tok, "BINARY")) {
            layout.binary = true;
            geo_text_skip_line(&src);
        } else {
            have_count_token = true;
        }
    }
    uint64_t header_line = src.line;
    if (layout.binary) {
        s = read_binary_body(&src, &layout, mesh, stats);
        goto done;
    }
    int64_t counts[4] = {0, 0, 0, 0};
    int ncounts = layout.ndim ? 3 : 2;
    int c0 = layout.ndim ? 0 : 1;
    for (int i = 0; i < ncounts; i++) {
        if (have_count_token) {
            have_count_token = false;
        } else if (!geo_text_next(&src, true, '#', &tok)) {
            s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: file ends in the OFF header (expected the %s)", name,
                         (unsigned long long)src.line, i + c0 == 0 ? "dimension" : "vertex and face counts");
            goto done;
        }
        header_line = tok.line;
        if (!geo_token_int64(&tok, &counts[i + c0]) || counts[i + c0] < 0) {
            s = geo_token_fail(&src, &tok, i + c0 == 0 ? "dimension" : i + c0 == 1 ? "vertex count" : "face count");
            goto done;
        }
    }
    if (geo_text_next(&src, false, '#', &tok)) {
        int64_t edges;
        if (!geo_token_int64(&tok, &edges)) {
            s = geo_token_fail(&src, &tok, "edge count");
            goto done;
        }
        geo_text_skip_line(&src);
    }
    if (layout.ndim) {
        if (counts[0] < 1 || counts[0] > 16) {
            s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: unsupported dimension %lld", name,
                         (unsigned long long)header_line, (long long)counts[0]);
            goto done;
        }
        layout.dim = (uint32_t)counts[0];
        if (layout.dim > 3)
            geo_read_warn(stats, "%s: %u-dimensional vertices: only the first 3 coordinates kept", name,
                          layout.dim);
    }
    s = read_text_body(&src, &layout, (uint64_t)counts[1], (uint64_t)counts[2], header_line, mesh, stats);
done:
    if (stats) {
        stats->bytes = geo_source_offset(&src);
        stats->lines = src.line;
        stats->positions = mesh->vertex_count;
        stats->normals = mesh->normals ? mesh->vertex_count : 0;
        stats->texcoords = mesh->uvs ? mesh->vertex_count : 0;
        stats->faces = mesh->face_count;
    }
    geo_source_close(&src);
    return s;
}

geo_status geo_off_write_stream(FILE *out, const char *path, const geo_mesh *mesh, const geo_write_options *options)
{
    geo_status check = geo_check_attributes_finite(mesh, options, path);
    if (check)
        return check;
    bool normals = mesh->normals && !options->no_normals;
    bool colors = mesh->colors && !options->no_colors;
    bool uvs = mesh->uvs && !options->no_uvs;
    geo_sink sink;
    geo_status s = geo_sink_open(&sink, out, path, mesh->allocator);
    if (s)
        return s;
    if (uvs)
        geo_sink_str(&sink, "ST");
    if (colors)
        geo_sink_char(&sink, 'C');
    if (normals)
        geo_sink_char(&sink, 'N');
    geo_sink_str(&sink, "OFF\n");
    geo_sink_uint(&sink, mesh->vertex_count);
    geo_sink_char(&sink, ' ');
    geo_sink_uint(&sink, mesh->face_count);
    geo_sink_str(&sink, " 0\n");
    for (uint32_t v = 0; v < mesh->vertex_count; v++) {
        const float *p = mesh->positions + (size_t)v * 3;
        geo_sink_float(&sink, p[0]);
        geo_sink_char(&sink, ' ');
        geo_sink_float(&sink, p[1]);
        geo_sink_char(&sink, ' ');
        geo_sink_float(&sink, p[2]);
        if (normals)
            for (int i = 0; i < 3; i++) {
                geo_sink_char(&sink, ' ');
                geo_sink_float(&sink, mesh->normals[(size_t)v * 3 + i]);
            }
        if (colors)
            for (int i = 0; i < 4; i++) {
                geo_sink_char(&sink, ' ');
                geo_sink_float(&sink, mesh->colors[(size_t)v * 4 + i]);
            }
        if (uvs)
            for (int i = 0; i < 2; i++) {
                geo_sink_char(&sink, ' ');
                geo_sink_float(&sink, mesh->uvs[(size_t)v * 2 + i]);
            }
        geo_sink_char(&sink, '\n');
    }
    for (uint32_t f = 0; f < mesh->face_count; f++) {
        uint32_t n = geo_mesh_face_size(mesh, f);
        const uint32_t *c = geo_mesh_face(mesh, f);
        geo_sink_uint(&sink, n);
        for (uint32_t i = 0; i < n; i++) {
            geo_sink_char(&sink, ' ');
            geo_sink_uint(&sink, c[i]);
        }
        geo_sink_char(&sink, '\n');
    }
    return geo_sink_close(&sink);
}
