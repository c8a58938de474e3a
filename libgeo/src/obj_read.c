/* Wavefront OBJ reading (book §8.2); the MTL libraries it names are read by mtl.c.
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
#include <stdarg.h>
#include <stdlib.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "geo/io.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/int_text.h"
#include "internal/formats.h"
#include "internal/hash_table.h"
#include "internal/obj_text.h"

#define READ_CHUNK ((size_t)1 << 18) /* stays in L2 between read() and parsing */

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
     * triple of its own (V_OWN_TRIPLE, listed in `owned`) or is unused. Only
     * the exceptions and extra vertices go into the id table (its ids: an
     * index into owned, or an extra vertex's EXTRA_BIT | number), so the
     * per-corner check is one byte, and at the end the file's vt/vn arrays
     * become the mesh's, patched where vertices differ. */
    uint8_t *state; /* per v */
    id_table table;
    triple_entry *owned; /* own triples in the table, in order */
    size_t owned_count, owned_cap;
    triple_entry *extra; /* extra vertices in order */
    /* When many positions have triples of their own (vt/vn numbered apart
     * from v, as many exporters do), those move from the table into a
     * per-position array: one direct load per corner instead of a hash. */
    uint32_t (*own)[2]; /* per v: t, n of vertex v's own triple; NULL until needed */
    size_t extra_count, extra_cap;
    bool any_uv, any_normal; /* some triple names a vt / vn */
    const uint32_t *pending; /* corners of the statement being read, not yet in the mesh */
    size_t pending_count;

    size_t face_cap, index_cap; /* mesh face_offsets (cap + 1), face arrays (cap), indices */
    uint32_t material;
    uint32_t smoothing;
    char *material_name; /* of the current usemtl, to skip repeats */
    geo_material_index materials; /* usemtl and every library's newmtl */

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

/* The triple behind a table id. */
static inline const triple_entry *triple_of(const obj_reader *r, uint32_t id)
{
    return id & EXTRA_BIT ? &r->extra[id & ~EXTRA_BIT] : &r->owned[id];
}

static inline uint64_t triple_hash(uint32_t v, uint32_t t, uint32_t n)
{
    uint32_t k[3] = {v, t, n};
    return hash_words3(k);
}

static uint64_t triple_rehash(const void *context, uint32_t id)
{
    const triple_entry *e = triple_of(context, id);
    return triple_hash(e->v, e->t, e->n);
}

static inline bool triple_is(const void *context, uint32_t id, const void *key)
{
    const triple_entry *e = triple_of(context, id), *k = key;
    return e->v == k->v && e->t == k->t && e->n == k->n;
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
    geo_status s = geo_id_table_init(&r->table, r->alloc, 512, triple_rehash, r);
    if (s)
        return s;
    const uint32_t *lists[4] = {m->indices, m->line_indices, m->point_indices, r->pending};
    uint64_t counts[4] = {m->face_offsets[m->face_count], m->line_count ? m->line_offsets[m->line_count] : 0,
                          m->point_count, r->pending_count};
    for (int l = 0; l < 4; l++)
        for (uint64_t i = 0; i < counts[l]; i++)
            r->state[lists[l][i]] = V_USUAL;
    return GEO_OK;
}

/* The vertex of triple (v, t, n) in the table, or NONE with *hash and
 * *slot where to insert it. */
static inline uint32_t table_find(const obj_reader *r, uint32_t v, uint32_t t, uint32_t n, uint64_t *hash, size_t *slot)
{
    triple_entry key = {v, t, n, 0};
    *hash = triple_hash(v, t, n);
    uint32_t id = id_table_find(&r->table, *hash, triple_is, r, &key, slot);
    return id == UINT32_MAX ? NONE : triple_of(r, id)->vertex;
}

/* Adds the triple of table id `id`, known not to be in the table yet. */
static geo_status table_insert_new(obj_reader *r, uint32_t id)
{
    const triple_entry *e = triple_of(r, id);
    uint64_t h = triple_hash(e->v, e->t, e->n);
    return id_table_insert_at(&r->table, id_table_free_slot(&r->table, h), h, id);
}

/* Moves the own triples out of the table into the per-position array. */
static geo_status move_own_triples(obj_reader *r)
{
    r->own = geo_alloc(r->alloc, r->pos_cap * sizeof *r->own);
    if (!r->own)
        return geo_fail_oom();
    for (size_t i = 0; i < r->owned_count; i++) {
        const triple_entry *e = &r->owned[i];
        r->own[e->vertex][0] = e->t;
        r->own[e->vertex][1] = e->n;
    }
    geo_free(r->alloc, r->owned, r->owned_cap * sizeof *r->owned);
    r->owned = NULL;
    r->owned_count = r->owned_cap = 0;
    memset(r->table.slots, 0xff, (r->table.mask + 1) * sizeof *r->table.slots);
    r->table.used = 0;
    for (size_t i = 0; i < r->extra_count; i++) {
        geo_status s = table_insert_new(r, r->extra[i].vertex);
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
        if (!grow_array(r->alloc, (void **)&r->owned, &r->owned_cap, r->owned_count + 1, sizeof(triple_entry)))
            return geo_fail_oom();
        uint32_t id = (uint32_t)r->owned_count;
        r->owned[r->owned_count++] = (triple_entry){v, t, n, v};
        /* no triple with this v is in the table: extras come after the first */
        geo_status s = table_insert_new(r, id);
        if (!s && r->owned_count > 4096 && r->owned_count > r->pos_count / 16)
            s = move_own_triples(r);
        return s;
    }
    uint64_t hash;
    size_t slot;
    uint32_t found = table_find(r, v, t, n, &hash, &slot);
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
    return id_table_insert_at(&r->table, slot, hash, id);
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
        return fail_at(r, "malformed %s index '%s'", what, geo_obj_token_text(*pp, tok, sizeof tok));
    }
    while (*p == '0' && is_digit(p[1]))
        p++;
    const char *first = p, *next = p;
    uint64_t v = 0;
    /* more than 10 significant digits is past any uint32 count: quoted as written */
    if (geo_parse_uint64(p, r->end, &v, &next) != GEO_INT_OK || next - first > 10)
        v = UINT64_MAX;
    *pp = next;
    if (v == 0)
        return fail_at(r, "%s index 0 is invalid (OBJ indices start at 1)", what);
    if (v > count) {
        if (v == UINT64_MAX)
        {
            char tok[40];
            return fail_at(r, "%s index %s out of range (%u %s)", what, geo_obj_token_text(start, tok, sizeof tok),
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
        return fail_at(r, "malformed corner '%s'", geo_obj_token_text(start, tok, sizeof tok));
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
        geo_strfree(m->allocator, m->groups[m->group_count].name);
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
    uint32_t id;
    geo_status found = geo_material_index_find(&r->materials, name, &id);
    if (found)
        return found;
    if (id == NONE) {
        if (!r->warned_undefined_material) {
            geo_obj_warn(r->stats, "%s:%llu: material '%s' is not defined in a material library", r->name,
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
    char *copy = geo_strdup(r->alloc, name);
    if (!copy)
        return geo_fail_oom();
    geo_strfree(r->alloc, r->material_name);
    r->material_name = copy;
    r->material = id;
    return GEO_OK;
}

/* The largest material library mtllib may name. Real libraries are a few
 * kilobytes and 64 MiB holds about a million materials; the cap keeps a
 * reference to something that is not a library (a huge file, a file that
 * grows while read) from taking the machine's memory. */
#define MTL_MAX_BYTES ((size_t)64 << 20)

typedef enum library_file {
    LIBRARY_READ,     /* *data holds the whole file */
    LIBRARY_MISSING,  /* cannot be opened */
    LIBRARY_SPECIAL,  /* not a regular file (a device, a FIFO, a directory) */
    LIBRARY_TOO_LARGE,
    LIBRARY_READ_ERROR
} library_file;

/* Reads a library named by mtllib, which need not be one: the open does not
 * block (O_NONBLOCK, so a FIFO with no writer returns at once) and fstat
 * decides before any byte is read, so a device (/dev/zero, a terminal) is
 * never read; the cap is checked against the size and again while reading. */
static geo_status read_library_file(const geo_allocator *a, const char *path, char **data, size_t *size,
                                    size_t *capacity, library_file *result)
{
    *result = LIBRARY_MISSING;
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0)
        return GEO_OK;
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        close(fd);
        *result = LIBRARY_SPECIAL;
        return GEO_OK;
    }
    if (st.st_size < 0 || (uint64_t)st.st_size > MTL_MAX_BYTES) {
        close(fd);
        *result = LIBRARY_TOO_LARGE;
        return GEO_OK;
    }
    /* one byte more than the size, so a file that grew is seen */
    size_t cap = (size_t)st.st_size + 1, n = 0;
    char *buf = geo_alloc(a, cap);
    if (!buf) {
        close(fd);
        return geo_fail_oom();
    }
    for (;;) {
        if (n == cap) {
            if (cap > MTL_MAX_BYTES) {
                *result = LIBRARY_TOO_LARGE;
                break;
            }
            size_t grown = cap * 2 > MTL_MAX_BYTES + 1 ? MTL_MAX_BYTES + 1 : cap * 2;
            char *b = geo_realloc(a, buf, cap, grown);
            if (!b) {
                geo_free(a, buf, cap);
                close(fd);
                return geo_fail_oom();
            }
            buf = b;
            cap = grown;
        }
        ssize_t got = read(fd, buf + n, cap - n);
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0) {
            *result = LIBRARY_READ_ERROR;
            break;
        }
        if (got == 0) {
            *result = LIBRARY_READ;
            break;
        }
        n += (size_t)got;
    }
    close(fd);
    if (*result != LIBRARY_READ) {
        geo_free(a, buf, cap);
        return GEO_OK;
    }
    *data = buf;
    *size = n;
    *capacity = cap;
    return GEO_OK;
}

/* A library's parse error for a warning about the OBJ: the library is a
 * file the OBJ pointed at, so a quoted token is kept only when it is
 * plainly a token (geo_obj_token_is_plain); anything else, such as a line of
 * a file that is no library at all, is left out. `path` leads the message
 * and is the OBJ's own text, kept as it is. */
static void plain_library_error(const char *error, const char *path, char *out, size_t size)
{
    size_t o = 0, plen = strlen(path);
    const char *p = error;
    if (strncmp(error, path, plen) == 0) {
        size_t k = plen < size - 1 ? plen : size - 1;
        memcpy(out, error, k);
        o = k;
        p = error + plen;
    }
    while (*p && o + 1 < size) {
        const char *close_quote = *p == '\'' ? strchr(p + 1, '\'') : NULL;
        if (!close_quote) {
            out[o++] = *p++;
            continue;
        }
        size_t n = (size_t)(close_quote - p - 1);
        const char *shown = geo_obj_token_is_plain(p + 1, n) ? NULL : "(text not shown)";
        size_t len = shown ? strlen(shown) : n + 2;
        if (o + len >= size)
            break;
        memcpy(out + o, shown ? shown : p, len);
        o += len;
        p = close_quote + 1;
    }
    out[o] = '\0';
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
    library_file result;
    /* A library that cannot be read or parsed only costs the materials, but
     * running out of memory fails the whole read. */
    geo_status s = read_library_file(a, path, &data, &size, &capacity, &result);
    *found = !s && result != LIBRARY_MISSING;
    unsigned long long line = (unsigned long long)r->line;
    if (!s && result == LIBRARY_SPECIAL)
        geo_obj_warn(r->stats, "%s:%llu: material library '%s' is not a regular file (not read)", r->name, line, path);
    else if (!s && result == LIBRARY_TOO_LARGE)
        geo_obj_warn(r->stats, "%s:%llu: material library '%s' is larger than the %zu MiB limit (not read)", r->name,
                     line, path, MTL_MAX_BYTES >> 20);
    else if (!s && result == LIBRARY_READ_ERROR)
        geo_obj_warn(r->stats, "%s:%llu: material library '%s' could not be read (not used)", r->name, line, path);
    if (!s && result == LIBRARY_READ) {
        s = geo_mtl_read_indexed(data, size, path, r->mesh, r->stats, &r->materials);
        if (s && s != GEO_ERR_OUT_OF_MEMORY) {
            char error[1024];
            plain_library_error(geo_last_error(), path, error, sizeof error);
            geo_obj_warn(r->stats, "%s:%llu: material library not used: %s", r->name, line, error);
        }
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
        m->material_library = geo_strdup(m->allocator, text);
        if (!m->material_library)
            return geo_fail_oom();
    }
    if (r->options->skip_materials)
        return GEO_OK;
    if (strcmp(r->name, "-") == 0 || strcmp(r->name, "<memory>") == 0) {
        geo_obj_warn(r->stats, "%s:%llu: material library '%s' not loaded (no directory to look in)", r->name,
                    (unsigned long long)r->line, text);
        return GEO_OK;
    }
    const char *slash = strrchr(r->name, '/');
    size_t dir_len = slash ? (size_t)(slash - r->name) + 1 : 0;
    bool found;
    geo_status s = load_library(r, r->name, dir_len, text, &found);
    if (s || found || !strpbrk(text, " \t"))
        goto done;
    char *list = geo_strdup(r->alloc, text);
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
        geo_obj_warn(r->stats, "%s:%llu: some of the material libraries '%s' were not found", r->name,
                    (unsigned long long)r->line, text);
    if (found)
        return s;
done:
    if (!s && !found)
        geo_obj_warn(r->stats, "%s:%llu: material library '%s' not found", r->name, (unsigned long long)r->line, text);
    return s;
}

static geo_status parse_smoothing(obj_reader *r, const char *text)
{
    uint32_t id;
    if (strcmp(text, "off") == 0 || strcmp(text, "0") == 0 || text[0] == '\0') {
        id = 0;
    } else {
        const char *end = text;
        uint64_t v = 0;
        if (!is_digit(text[0]) || geo_parse_uint64(text, text + strlen(text), &v, &end) != GEO_INT_OK || *end ||
            v > UINT32_MAX)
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
    int n = geo_obj_parse_floats(p, r->end, &r->line, r->name, v, kind == 0 ? 7 : 3);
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
            p = geo_obj_skip_to_eol(p, &r->line);
        } else {
            const char *kw = p;
            while (!ends_token(*p))
                p++;
            size_t n = (size_t)(p - kw);
            if (keyword_is(kw, n, "l") || keyword_is(kw, n, "p")) {
                s = parse_line_or_points(r, &p, kw[0] == 'l');
            } else if (keyword_is(kw, n, "g") || keyword_is(kw, n, "o")) {
                s = geo_obj_read_rest(&p, &r->line, &r->text);
                if (!s)
                    s = begin_group(r, r->text.size ? r->text.data : "default");
            } else if (keyword_is(kw, n, "usemtl")) {
                s = geo_obj_read_rest(&p, &r->line, &r->text);
                if (!s)
                    s = use_material(r, r->text.size ? r->text.data : "default");
            } else if (keyword_is(kw, n, "mtllib")) {
                s = geo_obj_read_rest(&p, &r->line, &r->text);
                if (!s && r->text.size)
                    s = parse_mtllib(r, r->text.data);
            } else if (keyword_is(kw, n, "s")) {
                s = geo_obj_read_rest(&p, &r->line, &r->text);
                if (!s)
                    s = parse_smoothing(r, r->text.data);
            } else {
                if (!r->unknown++) {
                    r->unknown_line = r->line;
                    snprintf(r->unknown_kw, sizeof r->unknown_kw, "%.*s", (int)(n < 24 ? n : 24), kw);
                }
                p = geo_obj_skip_to_eol(p, &r->line);
            }
        }
        if (s)
            return s;
        p = skip_blanks(p, &r->line);
        if (!is_eol(*p)) {
            char tok[40];
            return fail_at(r, "unexpected '%s'", geo_obj_token_text(p, tok, sizeof tok));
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
    if (r->table.slots)
        geo_id_table_free(&r->table);
    geo_free(a, r->owned, r->owned_cap * sizeof *r->owned);
    geo_free(a, r->extra, r->extra_cap * sizeof *r->extra);
    geo_strfree(a, r->material_name);
    geo_material_index_free(&r->materials);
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
    const size_t np_own = r->direct || gather ? 0 : r->owned_count;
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
        const triple_entry *list = pass == 0 ? r->owned : r->extra;
        size_t count = r->direct || gather ? 0 : pass == 0 ? np_own : ne;
        for (size_t i = 0; i < count; i++) {
            const triple_entry *e = &list[i];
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
    geo_material_index_init(&r.materials, mesh);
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
        geo_obj_warn(stats, "%s:%llu: skipped %llu unknown statement(s), the first '%s'", name,
                    (unsigned long long)r.unknown_line, (unsigned long long)r.unknown, r.unknown_kw);
    free_reader(&r);
    return s;
}
