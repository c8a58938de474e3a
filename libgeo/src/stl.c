/* STL (stereolithography), ASCII and binary.
 *
 * STL stores a triangle soup: every triangle repeats its corner positions.
 * The reader welds corners with bit-identical positions (+0 and -0 count as
 * equal) through a hash table, in linear time, so a closed solid reads back
 * as a closed indexed mesh. The stored facet normals are not kept: they are
 * per face, often wrong, and a welded mesh's normals come from its geometry.
 *
 * Binary or ASCII is decided by content: a file whose size is exactly
 * 84 + 50 * (its triangle count) is binary even when its header starts with
 * "solid", as many exporters write.
 */
#include <math.h>
#include <stdlib.h>

#include "geo/vecmath.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/format_io.h"
#include "internal/formats.h"
#include "internal/growable.h"
#include "internal/hash_table.h"

/* ---- welding ------------------------------------------------------------ */

/* Vertices are hashed by their stored (canonical) positions; the mesh, not
 * its positions array, is the context, as the array moves when it grows. */
static uint64_t stl_rehash(const void *context, uint32_t v)
{
    return hash_position(((const geo_mesh *)context)->positions + (size_t)v * 3);
}

/* Bitwise equality of the canonical bits. */
static inline bool stl_same(const void *context, uint32_t v, const void *key)
{
    return memcmp(((const geo_mesh *)context)->positions + (size_t)v * 3, key, 12) == 0;
}

static inline uint32_t canonical_bits(float f)
{
    uint32_t b;
    memcpy(&b, &f, 4);
    return b == 0x80000000u ? 0u : b;
}

static geo_status weld_init(id_table *w, const geo_allocator *a, geo_mesh *m, uint64_t expected)
{
    size_t cap = expected < ((size_t)1 << 30) ? (size_t)expected : ((size_t)1 << 30);
    return geo_id_table_init(w, a, cap, stl_rehash, m);
}

/* The index of the vertex at position p, adding it when new. */
static inline geo_status weld_vertex(id_table *w, geo_mesh *m, const float p[3], uint32_t *index)
{
    uint32_t k[3] = {canonical_bits(p[0]), canonical_bits(p[1]), canonical_bits(p[2])};
    uint64_t h = hash_words3(k);
    size_t slot;
    uint32_t found = id_table_find(w, h, stl_same, m, k, &slot);
    if (found != UINT32_MAX) {
        *index = found;
        return GEO_OK;
    }
    if (m->vertex_count == UINT32_MAX - 1)
        return geo_fail(GEO_ERR_LIMIT, "mesh too large: more than 2^32 vertices");
    if (m->vertex_count >= m->vertex_capacity) {
        geo_status s = geo_mesh_reserve(m, m->vertex_count + 1, m->face_count, m->face_offsets[m->face_count]);
        if (s)
            return s;
    }
    uint32_t v = m->vertex_count++;
    memcpy(m->positions + (size_t)v * 3, k, 12); /* canonical: -0 stored as +0 */
    *index = v;
    return id_table_insert_at(w, slot, h, v);
}

/* ---- binary ------------------------------------------------------------- */

static geo_status read_binary(geo_source *src, geo_mesh *mesh, geo_read_stats *stats)
{
    geo_source_need(src, 84);
    uint32_t count = geo_load_u32(src->buf + src->pos + 80, false);
    uint64_t size = geo_source_remaining(src);
    uint64_t needed = 84 + (uint64_t)count * 50;
    if (needed > size)
        return geo_fail(GEO_ERR_INVALID_DATA,
                        "%s: byte 80: binary STL declares %u triangles, which need %llu bytes, but the file has %llu",
                        src->name, count, (unsigned long long)needed, (unsigned long long)size);
    if (needed < size)
        geo_read_warn(stats, "%s: %llu bytes after the last triangle ignored", src->name,
                      (unsigned long long)(size - needed));
    char what[64];
    snprintf(what, sizeof what, "%u triangles", count);
    /* faces and indices, welded vertices (at most 3 per triangle), hash table */
    geo_status s = geo_check_declared(src, "byte 80", what, 0, (uint64_t)count * (16 + 36 + 16));
    if (s)
        return s;
    src->pos += 84;
    if ((s = geo_mesh_start(mesh, 0, 0, count, (uint64_t)count * 3)))
        return s;
    id_table weld;
    if ((s = weld_init(&weld, src->allocator, mesh, (uint64_t)count / 2 + 8)))
        return s;
    const size_t batch_max = ((size_t)1 << 20) / 50;
    uint32_t done = 0;
    while (!s && done < count) {
        size_t batch = count - done < batch_max ? count - done : batch_max;
        if (geo_source_need(src, batch * 50) < batch * 50) {
            s = geo_source_truncated(src, "triangles");
            break;
        }
        const unsigned char *p = src->buf + src->pos;
        for (size_t t = 0; t < batch && !s; t++, p += 50) {
            uint32_t *slot = NULL;
            if ((s = geo_mesh_append_face_slot(mesh, 3, &slot)))
                break;
            for (int c = 0; c < 3 && !s; c++) {
                float pos[3];
                for (int i = 0; i < 3; i++)
                    pos[i] = geo_load_f32(p + 12 + 12 * c + 4 * i, false);
                if (!isfinite(pos[0]) || !isfinite(pos[1]) || !isfinite(pos[2])) {
                    s = geo_fail(GEO_ERR_INVALID_DATA, "%s: byte %llu: triangle %zu has a non-finite vertex",
                                 src->name, (unsigned long long)(geo_source_offset(src) + t * 50), done + t);
                    break;
                }
                s = weld_vertex(&weld, mesh, pos, &slot[c]);
            }
        }
        src->pos += batch * 50;
        done += (uint32_t)batch;
    }
    geo_id_table_free(&weld);
    if (stats)
        stats->positions = (uint64_t)count * 3;
    return s;
}

/* ---- ASCII -------------------------------------------------------------- */

static geo_status expect_word(geo_source *src, const char *word, const char *context)
{
    geo_token tok;
    if (!geo_text_next(src, true, 0, &tok))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: file ends in %s (expected '%s')", src->name,
                        (unsigned long long)src->line, context, word);
    if (!geo_token_is_nocase(&tok, word)) {
        char q[48];
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: expected '%s' in %s, got %s", src->name,
                        (unsigned long long)tok.line, word, context, geo_token_quote(&tok, q, sizeof q));
    }
    return GEO_OK;
}

static geo_status read_ascii(geo_source *src, geo_mesh *mesh, geo_read_stats *stats)
{
    geo_status s = geo_mesh_start(mesh, 0, 0, 0, 0);
    if (s)
        return s;
    id_table weld;
    /* an ASCII facet takes at least ~100 bytes */
    if ((s = weld_init(&weld, src->allocator, mesh, geo_source_remaining(src) / 200 + 8)))
        return s;
    geo_token tok;
    uint32_t *corners = NULL;
    size_t corner_capacity = 0;
    uint64_t corner_total = 0, small = 0, bad_normals = 0;
    bool in_solid = false, any_solid = false;
    while (!s && geo_text_next(src, true, 0, &tok)) {
        if (geo_token_is_nocase(&tok, "solid")) {
            in_solid = any_solid = true;
            geo_text_skip_line(src); /* the solid's name */
            continue;
        }
        if (geo_token_is_nocase(&tok, "endsolid")) {
            in_solid = false;
            while (geo_text_next(src, false, 0, &tok))
                ; /* the solid's name */
            continue;
        }
        if (!geo_token_is_nocase(&tok, "facet") || !in_solid) {
            char q[48];
            s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: expected '%s', got %s", src->name,
                         (unsigned long long)tok.line, in_solid ? "facet' or 'endsolid" : "solid",
                         geo_token_quote(&tok, q, sizeof q));
            break;
        }
        uint64_t facet_line = tok.line;
        if ((s = expect_word(src, "normal", "a facet")))
            break;
        for (int i = 0; i < 3 && !s; i++) {
            float n;
            if (!geo_text_next(src, true, 0, &tok))
                s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: file ends in a facet normal", src->name,
                             (unsigned long long)src->line);
            else if (!geo_token_float(&tok, &n) && i == 0)
                bad_normals++; /* normals are not used: a NaN one costs nothing */
        }
        if (s || (s = expect_word(src, "outer", "a facet")) || (s = expect_word(src, "loop", "a facet")))
            break;
        size_t n = 0;
        for (;;) {
            if (!geo_text_next(src, true, 0, &tok)) {
                s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: file ends in the facet starting at line %llu", src->name,
                             (unsigned long long)src->line, (unsigned long long)facet_line);
                break;
            }
            if (geo_token_is_nocase(&tok, "endloop"))
                break;
            if (!geo_token_is_nocase(&tok, "vertex")) {
                char q[48];
                s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: expected 'vertex' or 'endloop', got %s", src->name,
                             (unsigned long long)tok.line, geo_token_quote(&tok, q, sizeof q));
                break;
            }
            float p[3];
            for (int i = 0; i < 3 && !s; i++) {
                if (!geo_text_next(src, true, 0, &tok))
                    s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: file ends in a vertex", src->name,
                                 (unsigned long long)src->line);
                else if (!geo_token_float(&tok, &p[i]))
                    s = geo_token_fail(src, &tok, "vertex coordinate");
            }
            if (s)
                break;
            if (!geo_grow(src->allocator, (void **)&corners, &corner_capacity, n + 1, sizeof *corners, 8)) {
                s = geo_fail_oom();
                break;
            }
            if ((s = weld_vertex(&weld, mesh, p, &corners[n])))
                break;
            n++;
        }
        if (s || (s = expect_word(src, "endfacet", "a facet")))
            break;
        corner_total += n;
        if (n < 3) {
            small++;
            continue;
        }
        uint32_t *slot = NULL;
        if ((s = geo_mesh_append_face_slot(mesh, (uint32_t)n, &slot)))
            break;
        memcpy(slot, corners, n * 4);
    }
    if (!s && !any_solid)
        s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: empty file (expected 'solid')", src->name,
                     (unsigned long long)src->line);
    if (!s && in_solid) /* also how a file cut between two facets shows */
        s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: file ends without 'endsolid'", src->name,
                     (unsigned long long)src->line);
    if (!s && small)
        geo_read_warn(stats, "%s: %llu facets with fewer than 3 vertices skipped", src->name,
                      (unsigned long long)small);
    if (!s && bad_normals)
        geo_read_warn(stats, "%s: %llu facets with unreadable normals (facet normals are not kept)", src->name,
                      (unsigned long long)bad_normals);
    geo_free(src->allocator, corners, corner_capacity * 4);
    geo_id_table_free(&weld);
    if (stats)
        stats->positions = corner_total;
    return s;
}

/* Binary unless it starts with "solid" and reads as text; the exact binary
 * size wins over the "solid" prefix. */
static bool looks_binary(geo_source *src)
{
    size_t have = geo_source_need(src, 512);
    const unsigned char *p = src->buf + src->pos;
    uint64_t size = geo_source_remaining(src);
    if (size >= 84 && have >= 84 && 84 + (uint64_t)geo_load_u32(p + 80, false) * 50 == size)
        return true;
    size_t i = 0;
    while (i < have && (p[i] == ' ' || p[i] == '\t' || p[i] == '\r' || p[i] == '\n'))
        i++;
    if (have - i >= 5) {
        geo_token t = {(const char *)p + i, 5, 1};
        if (geo_token_is_nocase(&t, "solid")) {
            for (size_t k = i; k < have; k++)
                if (p[k] < 9 || (p[k] > 13 && p[k] < 32) || p[k] == 127)
                    return size >= 84;
            return false;
        }
    }
    return size >= 84;
}

/* Under 84 bytes with binary bytes (control characters), or an 80..83-byte
 * file that does not start with "solid": what is left of a binary STL, which
 * the ASCII reader would report as "expected 'solid', got '????'". */
static bool short_binary(geo_source *src)
{
    uint64_t size = geo_source_remaining(src);
    if (size >= 84)
        return false;
    size_t have = geo_source_need(src, 84);
    const unsigned char *p = src->buf + src->pos;
    for (size_t k = 0; k < have; k++)
        if (p[k] < 9 || (p[k] > 13 && p[k] < 32) || p[k] == 127)
            return true;
    size_t i = 0;
    while (i < have && (p[i] == ' ' || p[i] == '\t' || p[i] == '\r' || p[i] == '\n'))
        i++;
    geo_token t = {(const char *)p + i, 5, 1};
    return size >= 80 && !(have - i >= 5 && geo_token_is_nocase(&t, "solid"));
}

geo_status geo_stl_read_stream(FILE *in, const char *name, const geo_read_options *options, geo_mesh *mesh,
                               geo_read_stats *stats)
{
    geo_source src;
    geo_status s = geo_source_open(&src, in, name, options);
    if (s)
        return s;
    if (geo_source_remaining(&src) == 0)
        s = geo_fail(GEO_ERR_INVALID_DATA, "%s: empty file", name);
    else if (looks_binary(&src))
        s = read_binary(&src, mesh, stats);
    else if (short_binary(&src))
        s = geo_fail(GEO_ERR_INVALID_DATA,
                     "%s: %llu bytes of binary data: a binary STL cut short (it needs an 80-byte header and a "
                     "4-byte triangle count, 84 bytes at least) or not an STL file",
                     name, (unsigned long long)geo_source_remaining(&src));
    else
        s = read_ascii(&src, mesh, stats);
    if (stats) {
        stats->bytes = geo_source_offset(&src);
        stats->lines = src.line;
        stats->faces = mesh->face_count;
        stats->welded_vertices = mesh->vertex_count;
    }
    geo_source_close(&src);
    return s;
}

/* ---- writing ------------------------------------------------------------ */

static void triangle_normal(const float *a, const float *b, const float *c, float out[3])
{
    double u[3], v[3], n[3];
    for (int i = 0; i < 3; i++) {
        u[i] = (double)b[i] - a[i];
        v[i] = (double)c[i] - a[i];
    }
    geo_d3_cross(u, v, n);
    double len = geo_d3_length(n);
    for (int i = 0; i < 3; i++)
        out[i] = len > 0 ? (float)(n[i] / len) : 0.0f;
}

geo_status geo_stl_write_stream(FILE *out, const char *path, const geo_mesh *mesh, const geo_write_options *options)
{
    uint64_t triangles = geo_mesh_triangle_count(mesh);
    if (options->binary && triangles > UINT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "%s: %llu triangles do not fit a binary STL", path ? path : "-",
                        (unsigned long long)triangles);
    geo_sink sink;
    geo_status s = geo_sink_open(&sink, out, path, mesh->allocator);
    if (s)
        return s;
    if (options->binary) {
        unsigned char header[84] = {0};
        /* must not begin with "solid", or readers take it for ASCII */
        memcpy(header, "binary STL written by libgeo", 28);
        geo_store_u32(header + 80, (uint32_t)triangles, false);
        geo_sink_bytes(&sink, header, 84);
    } else {
        geo_sink_str(&sink, "solid libgeo\n");
    }
    for (uint32_t f = 0; f < mesh->face_count; f++) {
        uint32_t n = geo_mesh_face_size(mesh, f);
        const uint32_t *idx = geo_mesh_face(mesh, f);
        const float *a = mesh->positions + (size_t)idx[0] * 3;
        for (uint32_t k = 1; k + 1 < n; k++) { /* fan from the first corner */
            const float *corner[3] = {a, mesh->positions + (size_t)idx[k] * 3, mesh->positions + (size_t)idx[k + 1] * 3};
            float normal[3];
            triangle_normal(corner[0], corner[1], corner[2], normal);
            if (options->binary) {
                unsigned char *p = (unsigned char *)geo_sink_room(&sink, 50);
                for (int i = 0; i < 3; i++)
                    geo_store_f32(p + 4 * i, normal[i], false);
                for (int c = 0; c < 3; c++)
                    for (int i = 0; i < 3; i++)
                        geo_store_f32(p + 12 + 12 * c + 4 * i, corner[c][i], false);
                p[48] = p[49] = 0;
                sink.used += 50;
                continue;
            }
            geo_sink_str(&sink, "facet normal");
            for (int i = 0; i < 3; i++) {
                geo_sink_char(&sink, ' ');
                geo_sink_float(&sink, normal[i]);
            }
            geo_sink_str(&sink, "\n outer loop\n");
            for (int c = 0; c < 3; c++) {
                geo_sink_str(&sink, "  vertex");
                for (int i = 0; i < 3; i++) {
                    geo_sink_char(&sink, ' ');
                    geo_sink_float(&sink, corner[c][i]);
                }
                geo_sink_char(&sink, '\n');
            }
            geo_sink_str(&sink, " endloop\nendfacet\n");
        }
    }
    if (!options->binary)
        geo_sink_str(&sink, "endsolid libgeo\n");
    return geo_sink_close(&sink);
}
