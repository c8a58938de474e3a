/* The bodies of the algorithm fuzz targets (fuzz_simplify, fuzz_uv, fuzz_csg,
 * fuzz_triangulate, fuzz_surface), shared with the tests that replay their
 * findings (test_fuzz_regressions) and feed them random meshes
 * (test_property), so all three check the same invariants.
 *
 * Inputs are small on purpose (at most 64 vertices, 96 faces, low levels):
 * an iteration must stay cheap for libFuzzer to run thousands a second. The
 * bytes choose the geometry from a coarse grid (so duplicated, collinear and
 * coplanar vertices are common), a scale from denormal to near FLT_MAX, and
 * now and then a special value (NaN, infinities, FLT_MAX, a raw float);
 * faces may repeat corners and leave vertices unused.
 *
 * Invariants, independent of the implementation: every call either returns
 * GEO_OK with a result that passes geo_mesh_check and geo_mesh_validate
 * (indices in range, finite coordinates and attributes) and keeps its
 * documented promises (a simplification never adds faces, a triangulation of
 * a simple polygon keeps its shoelace area, distances are >= 0 ...), or an
 * error status with a message in geo_last_error(); input with a non-finite
 * coordinate must be refused. A broken invariant aborts, which libFuzzer and
 * cmocka both report with the stack.
 *
 * Header-only (static functions): include it in exactly one file. */
#ifndef GEO_FUZZ_ALGO_HARNESS_H
#define GEO_FUZZ_ALGO_HARNESS_H

#include <float.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/bsp.h"
#include "geo/cgal_uv.h"
#include "geo/compare.h"
#include "geo/core.h"
#include "geo/lod.h"
#include "geo/lod_peer.h"
#include "geo/mesh.h"
#include "geo/opensubdiv.h"
#include "geo/patch.h"
#include "geo/pn.h"
#include "geo/polygon.h"
#include "geo/shapes.h"
#include "geo/subdivide.h"
#include "geo/uv.h"

#define FZ_MAX_VERTICES 64u
#define FZ_MAX_FACES 96u
/* Run the C++ peers too (CGAL, OpenMesh, OpenSubdiv): the fuzz targets always
 * do; the property test only on a subset of its cases, as they are slow. */
#define FZ_PEERS 1u
/* Or only part k of a group (the fuzz targets let a byte choose, so that one
 * iteration stays cheap; 0 there, and in the property test, runs them all). */
#define FZ_ONLY(k) ((unsigned)(k) << 8)
static inline bool fz_part(unsigned flags, unsigned k)
{
    return (flags >> 8) == 0 || (flags >> 8) == k + 1;
}

#define FZ_REQUIRE(cond, what) FZ_REQUIRE_IN("", cond, what)
/* The same, naming the call whose result broke it. */
#define FZ_REQUIRE_IN(call, cond, what)                                                                   \
    do {                                                                                                  \
        if (!(cond)) {                                                                                    \
            fprintf(stderr, "%s:%d: %s%sinvariant broken: %s (%s)\n", __FILE__, __LINE__, call, call[0] ? ": " : "", \
                    what, #cond);                                                                         \
            abort();                                                                                      \
        }                                                                                                 \
    } while (0)

/* ---- reading the bytes --------------------------------------------------- */

typedef struct fz_bytes {
    const uint8_t *data;
    size_t size, at;
} fz_bytes;

/* Past the end every read gives 0, so any input decodes to something. */
static inline uint8_t fz_u8(fz_bytes *b)
{
    return b->at < b->size ? b->data[b->at++] : 0;
}

static inline float fz_raw_float(fz_bytes *b)
{
    uint32_t u = 0;
    for (int i = 0; i < 4; i++)
        u = u << 8 | fz_u8(b);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

/* Scales from denormal to near overflow: the tolerances of every algorithm
 * are relative, and their arithmetic must neither underflow to nothing nor
 * overflow to infinity. */
static inline float fz_scale(uint8_t code)
{
    static const float scales[16] = {1.0f,  1.0f,   1.0f,   1.0f,    0.25f, 1e-3f, 1e3f,   1e-6f,
                                     1e6f,  1e-20f, 1e20f,  1e-38f,  1e30f, 3e37f, 1e-42f, 1e37f};
    return scales[code & 15];
}

/* A coordinate: mostly a point of a 33-step grid (so points coincide, line
 * up and share planes), sometimes a special value. */
static inline float fz_coord(fz_bytes *b, float scale)
{
    uint8_t c = fz_u8(b);
    if (c < 240)
        return (float)((int)(c % 33) - 16) * 0.125f * scale;
    switch (c - 240) {
    case 0: return NAN;
    case 1: return INFINITY;
    case 2: return -INFINITY;
    case 3: return FLT_MAX;
    case 4: return -FLT_MAX;
    case 5: return FLT_MIN;
    case 6: return 1e-45f;
    case 7: return -0.0f;
    case 8: return FLT_EPSILON * scale;
    case 9: return (1.0f + FLT_EPSILON) * scale;
    default: return fz_raw_float(b);
    }
}

/* An attribute value: finite, in a small range. */
static inline float fz_attr(fz_bytes *b)
{
    return (float)((int)(fz_u8(b) % 17) - 8) * 0.125f;
}

static inline bool fz_floats_finite(const float *v, size_t n)
{
    for (size_t i = 0; v && i < n; i++)
        if (!isfinite(v[i]))
            return false;
    return true;
}

static inline bool fz_mesh_finite(const geo_mesh *m)
{
    return fz_floats_finite(m->positions, (size_t)m->vertex_count * 3);
}

/* ---- building the input -------------------------------------------------- */

/* A mesh from the bytes: vertices (some unused, some equal), faces of 3
 * corners or (polygons) 3 to 6, corners possibly repeated; optional uvs and
 * normals. Or, with the first byte's top bit, a closed shape whose vertices
 * are then moved by the bytes (its topology stays closed; its geometry may
 * fold, collapse or self-intersect). */
static inline geo_mesh *fz_mesh(fz_bytes *b, bool polygons)
{
    uint8_t head = fz_u8(b);
    float scale = fz_scale(fz_u8(b));
    geo_mesh *m = NULL;
    if (head & 0x80) {
        static const geo_shape_kind kinds[] = {GEO_SHAPE_BOX,      GEO_SHAPE_ICOSPHERE, GEO_SHAPE_CYLINDER,
                                               GEO_SHAPE_SPHERE,   GEO_SHAPE_TORUS,     GEO_SHAPE_CONE};
        geo_shape_options so = geo_shape_options_default();
        uint8_t k = fz_u8(b);
        so.segments = 3 + k % 4;
        so.rings = 2 + (k >> 2) % 2;
        so.level = GEO_SHAPE_LEVEL_ZERO;
        so.seams = (head & 0x40) != 0;
        geo_shape_kind kind = kinds[(k >> 4) % (sizeof kinds / sizeof kinds[0])];
        if (kind == GEO_SHAPE_BOX)
            so.segments = 1 + k % 2;
        if (kind == GEO_SHAPE_TORUS)
            so.rings = 3;
        FZ_REQUIRE(geo_shape_create(kind, &so, &m) == GEO_OK, "a small shape builds");
        FZ_REQUIRE(m->vertex_count <= 4 * FZ_MAX_VERTICES, "the shapes stay small");
        float offset[3] = {fz_coord(b, 1.0f), fz_coord(b, 1.0f), fz_coord(b, 1.0f)};
        for (uint32_t v = 0; v < m->vertex_count; v++)
            for (int c = 0; c < 3; c++)
                m->positions[v * 3 + c] = m->positions[v * 3 + c] * scale + offset[c] * scale;
        /* move a few vertices, onto each other or anywhere */
        uint32_t moves = fz_u8(b) % 8;
        for (uint32_t i = 0; i < moves; i++) {
            uint32_t v = fz_u8(b) % m->vertex_count, w = fz_u8(b) % m->vertex_count;
            uint8_t how = fz_u8(b);
            for (int c = 0; c < 3; c++)
                m->positions[v * 3 + c] = how & 1 ? m->positions[w * 3 + c] : fz_coord(b, scale);
        }
        if (!(head & 0x20))
            geo_mesh_drop_attributes(m, GEO_ATTR_NORMAL | GEO_ATTR_UV);
        return m;
    }
    FZ_REQUIRE(geo_mesh_create(NULL, &m) == GEO_OK, "an empty mesh");
    uint32_t n = 1 + fz_u8(b) % FZ_MAX_VERTICES, first;
    FZ_REQUIRE(geo_mesh_add_vertices(m, n, &first) == GEO_OK, "vertices");
    for (uint32_t i = 0; i < n * 3; i++)
        m->positions[i] = fz_coord(b, scale);
    unsigned attributes = (head & 1 ? GEO_ATTR_UV : 0) | (head & 2 ? GEO_ATTR_NORMAL : 0) |
                          (head & 4 ? GEO_ATTR_COLOR : 0);
    FZ_REQUIRE(geo_mesh_enable_attributes(m, attributes) == GEO_OK, "attributes");
    for (uint32_t i = 0; m->uvs && i < n * 2; i++)
        m->uvs[i] = fz_attr(b);
    for (uint32_t i = 0; m->normals && i < n * 3; i++)
        m->normals[i] = fz_attr(b);
    for (uint32_t i = 0; m->colors && i < n * 4; i++)
        m->colors[i] = fz_attr(b) * 0.5f + 0.5f;
    uint32_t faces = fz_u8(b) % (FZ_MAX_FACES + 1);
    for (uint32_t f = 0; f < faces && b->at < b->size; f++) {
        uint32_t corners[6], size = polygons ? 3 + fz_u8(b) % 4 : 3;
        for (uint32_t c = 0; c < size; c++)
            corners[c] = fz_u8(b) % n;
        FZ_REQUIRE(geo_mesh_add_face(m, corners, size) == GEO_OK, "a face");
    }
    return m;
}

static inline geo_mesh *fz_copy(const geo_mesh *m)
{
    geo_mesh *c = NULL;
    FZ_REQUIRE(geo_mesh_copy(m, &c) == GEO_OK, "a copy");
    return c;
}

/* ---- checking results ---------------------------------------------------- */

/* An error must say what went wrong. */
static inline void fz_failed(geo_status s)
{
    FZ_REQUIRE(s > GEO_OK && s <= GEO_ERR_UNSUPPORTED, "a known status");
    const char *message = geo_last_error();
    FZ_REQUIRE(message && message[0], "an error has a message");
}

/* A result mesh: in range, finite, and its topology can be reported. */
static inline void fz_check_mesh(const geo_mesh *m, const char *what)
{
    FZ_REQUIRE_IN(what, m != NULL, "a result");
    if (geo_mesh_check(m) != GEO_OK)
        fprintf(stderr, "%s: %s\n", what, geo_last_error());
    FZ_REQUIRE_IN(what, geo_mesh_check(m) == GEO_OK, "the result passes geo_mesh_check");
    FZ_REQUIRE_IN(what, fz_floats_finite(m->normals, (size_t)m->vertex_count * 3),
                  "finite normals");
    FZ_REQUIRE_IN(what, fz_floats_finite(m->uvs, (size_t)m->vertex_count * 2), "finite uvs");
    FZ_REQUIRE_IN(what, fz_floats_finite(m->colors, (size_t)m->vertex_count * 4), "finite colours");
    geo_mesh_report r;
    FZ_REQUIRE_IN(what, geo_mesh_validate(m, &r) == GEO_OK, "the result validates");
    FZ_REQUIRE_IN(what, r.vertices == m->vertex_count && r.faces == m->face_count, "the report counts the mesh");
    FZ_REQUIRE_IN(what, r.unreferenced_vertices <= m->vertex_count, "unreferenced <= vertices");
}

/* The common rule: OK with a checked mesh, or a failure with a message; and
 * input with a non-finite coordinate is never OK. Returns s == GEO_OK. */
static inline bool fz_outcome(geo_status s, const geo_mesh *result, bool input_finite, const char *what)
{
    if (s != GEO_OK) {
        fz_failed(s);
        return false;
    }
    if (!input_finite) {
        fprintf(stderr, "%s accepted a non-finite coordinate\n", what);
        abort();
    }
    if (result)
        fz_check_mesh(result, what);
    return true;
}

/* ---- simplify: every LOD mode and backend, then compare ------------------ */

static inline void fz_compare_pair(const geo_mesh *a, const geo_mesh *b, fz_bytes *bytes, bool finite)
{
    geo_compare_options o = geo_compare_options_default();
    o.samples = 16 + fz_u8(bytes) % 64;
    o.seed = 1 + fz_u8(bytes);
    geo_compare_stats ab, ba;
    geo_status s = geo_mesh_compare(a, b, &o, &ab);
    if (!fz_outcome(s, NULL, finite, "geo_mesh_compare"))
        return;
    double slack = 1e-9 * (ab.hausdorff + 1e-300);
    FZ_REQUIRE(ab.hausdorff_a_to_b >= 0 && ab.hausdorff_b_to_a >= 0, "distances >= 0");
    FZ_REQUIRE(ab.hausdorff == fmax(ab.hausdorff_a_to_b, ab.hausdorff_b_to_a), "hausdorff is the larger side");
    FZ_REQUIRE(ab.mean >= 0 && ab.mean <= ab.hausdorff + slack, "0 <= mean <= hausdorff");
    FZ_REQUIRE(ab.rms >= ab.mean - slack && ab.rms <= ab.hausdorff + slack, "mean <= rms <= hausdorff");
    FZ_REQUIRE(ab.diag >= 0 && ab.flips <= b->face_count, "diag >= 0, flips <= faces");
    /* B's samples in (a, b) are seeded seed + 1; in (b, a) they are A's, with
     * the seed as given: the same samples, so the same one-sided figure. */
    o.seed += 1;
    s = geo_mesh_compare(b, a, &o, &ba);
    FZ_REQUIRE(s == GEO_OK, "compare is symmetric in what it accepts");
    FZ_REQUIRE(ba.hausdorff_a_to_b == ab.hausdorff_b_to_a, "the same samples give the same distance");
    FZ_REQUIRE(ba.samples_a == ab.samples_b, "the same samples");
}

/* in_faces: the peers leave a mesh they need not simplify as it is (polygons too). */
static inline void fz_check_simplified(geo_status s, const geo_mesh *m, uint64_t triangles_in, bool finite,
                                       const geo_lod_stats *st, const char *what, uint32_t in_faces)
{
    if (!fz_outcome(s, m, finite, what))
        return;
    FZ_REQUIRE_IN(what, geo_mesh_is_triangles(m) || m->face_count == in_faces, "a simplification gives triangles");
    FZ_REQUIRE_IN(what, m->face_count <= triangles_in, "a simplification never adds faces");
    FZ_REQUIRE_IN(what, st->triangles_out == geo_mesh_triangle_count(m), "stats count the result");
    FZ_REQUIRE_IN(what, !(st->error < 0) && !(st->error_relative < 0), "error >= 0");
}

static inline void fz_simplify_levels(const geo_mesh *in, fz_bytes *b, const geo_lod_options *options, uint8_t c,
                                      uint64_t triangles_in, bool finite)
{
    /* several levels in one pass, ratios decreasing (or, now and then, not) */
    double ratios[3];
    uint32_t count = 1 + fz_u8(b) % 3;
    ratios[0] = 1.0 - fz_u8(b) / 512.0;
    for (uint32_t i = 1; i < count; i++)
        ratios[i] = ratios[i - 1] * (fz_u8(b) + 1) / 256.0;
    if (c & 0x80)
        ratios[count - 1] = fz_u8(b) & 1 ? 0.0 : 2.0;
    geo_mesh *levels[3] = {NULL, NULL, NULL};
    geo_lod_stats level_stats[3];
    geo_status s = geo_lod_simplify_levels(in, options, ratios, count, levels, level_stats);
    for (uint32_t i = 0; i < count; i++) {
        fz_check_simplified(s, levels[i], triangles_in, finite, &level_stats[i], "geo_lod_simplify_levels",
                            UINT32_MAX);
        if (s == GEO_OK && i > 0 && levels[i]->face_count > levels[i - 1]->face_count) {
            fprintf(stderr, "levels of %llu triangles: ratio %.17g gave %u, ratio %.17g gave %u\n",
                    (unsigned long long)triangles_in, ratios[i - 1], levels[i - 1]->face_count, ratios[i],
                    levels[i]->face_count);
            FZ_REQUIRE(false, "coarser levels have no more faces");
        }
    }
    for (uint32_t i = 0; i < count; i++)
        geo_mesh_destroy(levels[i]);
}

static inline void fz_progressive(const geo_mesh *in, const geo_lod_options *options, bool finite)
{
    /* the progressive mesh and some of its levels */
    geo_progressive_mesh *pm = NULL;
    geo_lod_stats st;
    geo_status s = geo_lod_progressive(in, options, &pm, &st);
    if (fz_outcome(s, pm ? pm->mesh : NULL, finite, "geo_lod_progressive")) {
        const geo_mesh *pmm = pm->mesh;
        FZ_REQUIRE(pm->base_vertices <= pmm->vertex_count, "base <= vertices");
        for (uint32_t v = 0; v < pmm->vertex_count; v++) {
            FZ_REQUIRE(pm->collapse_to[v] <= v, "collapse targets come first");
            FZ_REQUIRE((pm->collapse_to[v] == v) == (v < pm->base_vertices), "only base vertices stay");
        }
        for (uint32_t f = 1; f < pmm->face_count; f++)
            FZ_REQUIRE(pm->face_level[f - 1] <= pm->face_level[f], "triangles sorted by level");
        uint32_t previous = 0;
        for (uint32_t n = pm->base_vertices; n <= pmm->vertex_count; n += 1 + pmm->vertex_count / 4) {
            uint32_t t = geo_progressive_triangle_count(pm, n);
            FZ_REQUIRE(t >= previous && t <= pmm->face_count, "finer levels have more triangles");
            previous = t;
            geo_mesh *level = NULL;
            s = geo_progressive_extract(pm, n, &level);
            if (fz_outcome(s, level, true, "geo_progressive_extract"))
                FZ_REQUIRE(level->face_count <= t, "a level has its triangles");
            geo_mesh_destroy(level);
        }
    }
    geo_progressive_destroy(pm);
}

static inline void fz_simplify(const geo_mesh *in, fz_bytes *b, unsigned flags)
{
    bool finite = fz_mesh_finite(in);
    uint64_t triangles_in = geo_mesh_triangle_count(in);
    geo_lod_options o = geo_lod_options_default();
    uint8_t c = fz_u8(b);
    o.mode = c & 1 ? GEO_LOD_HALFEDGE : GEO_LOD_COLLAPSE;
    o.lock_border = (c & 2) != 0;
    o.keep_seams_free = (c & 4) != 0;
    switch ((c >> 3) & 3) {
    case 0: o.target_ratio = (fz_u8(b) + 1) / 256.0; break;
    case 1: o.max_error = fz_u8(b) / 1024.0; break;
    case 2: o.target_triangles = fz_u8(b); break;
    default:
        o.target_ratio = (fz_u8(b) + 1) / 256.0;
        o.max_error = fz_u8(b) / 256.0;
        break;
    }
    if (c & 0x20)
        for (int i = 0; i < 3; i++)
            o.attribute_weights[i] = fz_u8(b) / 64.0f;
    if (c & 0x40)
        o.border_weight = fz_u8(b) / 8.0f;

    geo_lod_stats st;
    geo_mesh *m;
    geo_status s;
    if (fz_part(flags, 0)) {
        m = fz_copy(in);
        s = geo_lod_simplify(m, &o, &st);
        fz_check_simplified(s, m, triangles_in, finite, &st, "geo_lod_simplify", UINT32_MAX);
        if (s == GEO_OK)
            fz_compare_pair(in, m, b, finite);
        geo_mesh_destroy(m);
    }
    if (fz_part(flags, 1))
        fz_simplify_levels(in, b, &o, c, triangles_in, finite);
    if (fz_part(flags, 2))
        fz_progressive(in, &o, finite);

    if ((flags & FZ_PEERS) && fz_part(flags, 3)) {
        static const geo_lod_backend peers[] = {GEO_LOD_BACKEND_OPENMESH, GEO_LOD_BACKEND_CGAL};
        for (size_t i = 0; i < 2; i++) {
            m = fz_copy(in);
            s = geo_lod_peer_simplify(m, peers[i], &o, &st);
            if (!geo_lod_backend_available(peers[i]))
                FZ_REQUIRE(s == GEO_ERR_UNSUPPORTED, "a missing backend says so");
            fz_check_simplified(s, m, triangles_in, finite, &st, geo_lod_backend_name(peers[i]), in->face_count);
            geo_mesh_destroy(m);
        }
    }
}

/* ---- uv: every map, and CGAL's LSCM -------------------------------------- */

static inline void fz_uv(const geo_mesh *in, fz_bytes *b, unsigned flags)
{
    bool finite = fz_mesh_finite(in);
    for (int map = GEO_UV_PLANAR; map <= GEO_UV_LSCM; map++) {
        if ((map == GEO_UV_LSCM && !(flags & FZ_PEERS)) || !fz_part(flags, (unsigned)map))
            continue;
        geo_uv_options o = geo_uv_options_default();
        o.map = (geo_uv_map)map;
        uint8_t c = fz_u8(b);
        if (c & 1)
            for (int i = 0; i < 3; i++)
                o.axis[i] = fz_coord(b, 1.0f);
        if (c & 2) {
            o.has_center = true;
            for (int i = 0; i < 3; i++)
                o.center[i] = fz_coord(b, 1.0f);
        }
        if (c & 4)
            for (int i = 0; i < 2; i++) {
                o.scale[i] = fz_attr(b) * 4.0f;
                o.offset[i] = fz_attr(b);
            }
        o.no_seams = (c & 8) != 0;
        bool options_finite = fz_floats_finite(o.axis, 3) && fz_floats_finite(o.center, 3);
        geo_mesh *m = fz_copy(in);
        geo_uv_stats st;
        geo_status s = geo_mesh_generate_uvs(m, &o, &st);
        if (fz_outcome(s, m, finite && options_finite, geo_uv_map_name(o.map))) {
            FZ_REQUIRE(m->uvs != NULL, "uvs generated");
            FZ_REQUIRE(m->vertex_count >= in->vertex_count, "uv maps only add vertices");
            FZ_REQUIRE(st.vertices_before == in->vertex_count && st.vertices_after == m->vertex_count,
                       "stats count the vertices");
            geo_uv_stats measured;
            s = geo_uv_measure(m, &measured);
            if (s != GEO_OK)
                fz_failed(s);
        }
        geo_mesh_destroy(m);
    }
    if ((flags & FZ_PEERS) && fz_part(flags, 5)) {
        geo_mesh *m = fz_copy(in);
        geo_status s = geo_cgal_uv_lscm(m);
        if (fz_outcome(s, m, finite, "geo_cgal_uv_lscm"))
            FZ_REQUIRE(m->uvs != NULL && m->vertex_count == in->vertex_count, "lscm writes uvs in place");
        geo_mesh_destroy(m);
    }
}

/* ---- csg (both backends) and the BSP tree it rests on -------------------- */

static inline void fz_bsp(const geo_mesh *in, fz_bytes *b)
{
    bool finite = fz_mesh_finite(in);
    geo_bsp_options o = geo_bsp_options_default();
    uint8_t c = fz_u8(b);
    o.strategy = (geo_bsp_strategy)(c % 3);
    o.seed = fz_u8(b);
    if (c & 4)
        o.candidates = 1 + fz_u8(b) % 8;
    if (c & 8)
        o.epsilon = fz_u8(b) / 1024.0;
    if (c & 16)
        o.max_depth = 1 + fz_u8(b) % 16;
    if (c & 32)
        o.memory_limit = 1024u + 64u * fz_u8(b);
    geo_bsp *bsp = NULL;
    geo_bsp_stats st;
    geo_status s = geo_bsp_build(in, &o, &bsp, &st);
    if (!fz_outcome(s, NULL, finite, "geo_bsp_build"))
        return;
    uint32_t n = geo_bsp_fragment_count(bsp);
    FZ_REQUIRE(n == st.fragments && st.degenerate <= in->face_count, "bsp stats");
    for (uint32_t f = 0; f < n; f++) {
        uint32_t corners = 0, source = UINT32_MAX;
        const geo_poly_vertex *p = geo_bsp_fragment(bsp, f, &corners, &source);
        FZ_REQUIRE(p && corners >= 3 && source < in->face_count, "a fragment of a face");
        for (uint32_t k = 0; k < corners; k++)
            for (int i = 0; i < 3; i++)
                FZ_REQUIRE(isfinite(p[k].position[i]), "finite fragments");
    }
    uint32_t *order = malloc(((size_t)n + 1) * sizeof *order);
    uint8_t *seen = calloc((size_t)n + 1, 1);
    FZ_REQUIRE(order && seen, "memory");
    for (int pass = 0; pass < 2; pass++) {
        double eye[3] = {fz_coord(b, 4.0f), fz_coord(b, 4.0f), fz_coord(b, 4.0f)};
        double frustum[8][3];
        bool culled = pass == 1 && (fz_u8(b) & 1);
        for (int k = 0; k < 8; k++)
            for (int i = 0; i < 3; i++)
                frustum[k][i] = eye[i] + ((k >> i) & 1 ? 1.0 : -1.0) * (1 + fz_u8(b) % 8);
        uint32_t count = UINT32_MAX;
        s = geo_bsp_order(bsp, eye, pass == 1, culled ? (const double(*)[3])frustum : NULL, order, &count);
        if (s != GEO_OK) {
            fz_failed(s);
            continue;
        }
        FZ_REQUIRE(count <= n && (culled || count == n), "an order lists every fragment once");
        memset(seen, 0, (size_t)n + 1);
        for (uint32_t i = 0; i < count; i++) {
            FZ_REQUIRE(order[i] < n && !seen[order[i]], "an order is a permutation");
            seen[order[i]] = 1;
        }
        geo_mesh *frag = NULL;
        s = geo_bsp_fragments_mesh(bsp, order, count, &frag);
        fz_outcome(s, frag, true, "geo_bsp_fragments_mesh");
        geo_mesh_destroy(frag);
        geo_side side = geo_bsp_classify_point(bsp, eye);
        FZ_REQUIRE(side == GEO_SIDE_ON || side == GEO_SIDE_FRONT || side == GEO_SIDE_BACK, "a point has a side");
    }
    free(seen);
    free(order);
    geo_bsp_destroy(bsp);
}

static inline void fz_csg(const geo_mesh *a, const geo_mesh *b_mesh, fz_bytes *b, unsigned flags)
{
    bool finite = fz_mesh_finite(a) && fz_mesh_finite(b_mesh);
    if (fz_part(flags, 0))
        fz_bsp(a, b);
    for (int backend = GEO_CSG_BSP; backend <= GEO_CSG_CGAL; backend++) {
        if ((backend == GEO_CSG_CGAL && !(flags & FZ_PEERS)) || !fz_part(flags, 1u + (unsigned)backend))
            continue;
        geo_csg_options o;
        memset(&o, 0, sizeof o);
        o.backend = (geo_csg_backend)backend;
        o.bsp = geo_bsp_options_default();
        uint8_t c = fz_u8(b);
        o.bsp.strategy = (geo_bsp_strategy)(c % 3);
        /* a bound that small inputs can reach, so the limit paths run too */
        o.bsp.memory_limit = c & 4 ? 4096u + 256u * fz_u8(b) : 64u << 20;
        geo_csg_op op = (geo_csg_op)((c >> 3) % 3);
        geo_mesh *out = NULL;
        geo_csg_stats st;
        geo_status s = geo_csg(op, a, b_mesh, &o, &out, &st);
        if (fz_outcome(s, out, finite, geo_csg_backend_name(o.backend)))
            FZ_REQUIRE(st.polygons_out == out->face_count, "stats count the result");
        geo_mesh_destroy(out);
    }
}

/* ---- triangulation: 2D polygons with holes, and mesh faces --------------- */

/* Proper or touching intersection of segments pq and rs (exact for the grid
 * coordinates the harness makes: small integers times a power of two). */
static inline double fz_orient(const double *a, const double *b, const double *c)
{
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

static inline bool fz_on_segment(const double *p, const double *q, const double *r)
{
    return fmin(p[0], q[0]) <= r[0] && r[0] <= fmax(p[0], q[0]) && fmin(p[1], q[1]) <= r[1] &&
           r[1] <= fmax(p[1], q[1]);
}

static inline bool fz_segments_meet(const double *p, const double *q, const double *r, const double *s)
{
    double d1 = fz_orient(r, s, p), d2 = fz_orient(r, s, q), d3 = fz_orient(p, q, r), d4 = fz_orient(p, q, s);
    if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
        return true;
    return (d1 == 0 && fz_on_segment(r, s, p)) || (d2 == 0 && fz_on_segment(r, s, q)) ||
           (d3 == 0 && fz_on_segment(p, q, r)) || (d4 == 0 && fz_on_segment(p, q, s));
}

/* A simple ring: at least 3 points, no two edges meeting except neighbours
 * at their shared corner, and an area. */
static inline bool fz_ring_simple(const double *xy, uint32_t n)
{
    if (n < 3)
        return false;
    for (uint32_t i = 0; i < n; i++)
        for (uint32_t j = i + 1; j < n; j++) {
            const double *p = xy + 2 * i, *q = xy + 2 * ((i + 1) % n);
            const double *r = xy + 2 * j, *s = xy + 2 * ((j + 1) % n);
            if (j == i + 1 || (i == 0 && j == n - 1)) {
                /* neighbours share one corner: they must not fold back onto each other */
                const double *a = j == i + 1 ? p : r, *m = j == i + 1 ? q : p, *z = j == i + 1 ? s : q;
                if (fz_orient(a, m, z) == 0 && (a[0] - m[0]) * (z[0] - m[0]) + (a[1] - m[1]) * (z[1] - m[1]) >= 0)
                    return false;
                continue;
            }
            if (fz_segments_meet(p, q, r, s))
                return false;
        }
    double area = 0;
    for (uint32_t i = 0; i < n; i++)
        area += fz_orient(xy, xy + 2 * i, xy + 2 * ((i + 1) % n));
    return area != 0;
}

static inline void fz_check_triangulation(const geo_polygon2d *poly, const geo_triangulation *t, bool simple,
                                   geo_triangulate_method method, const geo_triangulate_stats *st)
{
    uint32_t input_points = poly->ring_offsets[poly->ring_count];
    FZ_REQUIRE(t->point_count >= input_points, "the input points come first");
    for (uint32_t i = 0; i < input_points * 2; i++)
        FZ_REQUIRE(t->points[i] == poly->xy[i], "the input points are kept");
    for (uint32_t i = 0; i < t->point_count * 2; i++)
        FZ_REQUIRE(isfinite(t->points[i]), "finite points");
    for (uint32_t i = 0; i < t->triangle_count * 3; i++)
        FZ_REQUIRE(t->triangles[i] < t->point_count, "triangle corners in range");
    FZ_REQUIRE(st->triangles == t->triangle_count, "stats count the triangles");
    if (simple && method != GEO_TRIANGULATE_FAN) {
        double area = geo_polygon2d_area(poly), sum = 0;
        for (uint32_t i = 0; i < t->triangle_count; i++) {
            const double *a = t->points + 2 * t->triangles[3 * i], *b = t->points + 2 * t->triangles[3 * i + 1],
                         *c = t->points + 2 * t->triangles[3 * i + 2];
            double twice = fz_orient(a, b, c);
            FZ_REQUIRE(twice >= 0, "triangles wind counter-clockwise");
            sum += 0.5 * twice;
        }
        if (!(fabs(sum - area) <= 1e-9 * area)) {
            fprintf(stderr, "%s: triangle area %.17g, shoelace area %.17g\n", geo_triangulate_method_name(method),
                    sum, area);
            abort();
        }
    }
}

/* Every method on one polygon; `simple`: a simple ring, whose area the
 * triangles must cover exactly (fan only promises that for convex ones). */
static inline void fz_triangulate_polygon(const geo_polygon2d *poly, bool simple, unsigned flags)
{
    uint32_t points = poly->ring_offsets[poly->ring_count];
    bool finite = true;
    for (uint32_t i = 0; i < points * 2; i++)
        finite = finite && isfinite(poly->xy[i]);
    for (int method = GEO_TRIANGULATE_EAR; method <= GEO_TRIANGULATE_VECTOR; method++) {
        if (method == GEO_TRIANGULATE_CDT && !(flags & FZ_PEERS))
            continue;
        geo_triangulate_options o = geo_triangulate_options_default();
        o.method = (geo_triangulate_method)method;
        geo_triangulation t;
        memset(&t, 0, sizeof t);
        geo_triangulate_stats st;
        geo_status s = geo_polygon2d_triangulate(poly, &o, &t, &st);
        if (s == GEO_OK) {
            FZ_REQUIRE(finite, "a non-finite point is refused");
            fz_check_triangulation(poly, &t, simple, o.method, &st);
        } else {
            fz_failed(s);
        }
        geo_triangulation_free(&t);
    }
}

/* A polygon with up to 4 rings (the first the outline) of up to 16 points. */
static inline void fz_polygon2d(fz_bytes *b, unsigned flags)
{
    double xy[2 * 64];
    uint32_t offsets[5] = {0};
    uint8_t c = fz_u8(b);
    uint32_t rings = 1 + (c & 3);
    /* scale a power of two, so the grid points and the simplicity test stay exact */
    double scale = ldexp(1.0, (int)(fz_u8(b) % 161) - 80);
    bool specials = false;
    for (uint32_t r = 0; r < rings; r++) {
        uint32_t n = fz_u8(b) % 17;
        offsets[r + 1] = offsets[r] + n;
        for (uint32_t i = 0; i < n * 2; i++) {
            float v = fz_coord(b, 1.0f);
            double grid = (double)v;
            if (!(fabs(grid) <= 2.0) || grid != ldexp(floor(ldexp(grid, 3)), -3))
                specials = true;
            xy[2 * offsets[r] + i] = grid * scale;
        }
    }
    geo_polygon2d poly = {xy, offsets, rings};
    fz_triangulate_polygon(&poly, !specials && rings == 1 && fz_ring_simple(xy, offsets[1]), flags);
}

static inline void fz_mesh_triangulate(const geo_mesh *in, fz_bytes *b, unsigned flags)
{
    bool finite = fz_mesh_finite(in);
    (void)b;
    for (int method = GEO_TRIANGULATE_EAR; method <= GEO_TRIANGULATE_VECTOR; method++) {
        if (method == GEO_TRIANGULATE_CDT && !(flags & FZ_PEERS))
            continue;
        geo_triangulate_options o = geo_triangulate_options_default();
        o.method = (geo_triangulate_method)method;
        geo_mesh *m = fz_copy(in);
        geo_triangulate_stats st;
        geo_status s = geo_mesh_triangulate(m, &o, &st);
        if (fz_outcome(s, m, finite, geo_triangulate_method_name(o.method))) {
            FZ_REQUIRE(geo_mesh_is_triangles(m), "a triangulation gives triangles");
            FZ_REQUIRE(!(st.deviation < 0) && !(st.area_after < 0), "areas >= 0");
        }
        geo_mesh_destroy(m);
    }
}

/* ---- surfaces: normals, PN triangles, subdivision, patches --------------- */

static inline void fz_normals(const geo_mesh *in, fz_bytes *b)
{
    bool finite = fz_mesh_finite(in);
    geo_normal_options o = geo_normal_options_default();
    uint8_t c = fz_u8(b);
    o.weight = (geo_normal_weight)(c % 3);
    o.crease_angle_degrees = c & 4 ? (float)(fz_u8(b) % 181) : 0.0f;
    geo_mesh *m = fz_copy(in);
    geo_status s = geo_mesh_compute_normals(m, &o);
    if (fz_outcome(s, m, finite, "geo_mesh_compute_normals")) {
        FZ_REQUIRE(m->normals && m->vertex_count >= in->vertex_count && m->face_count == in->face_count,
                   "normals added, faces kept");
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            const float *n = m->normals + 3 * v;
            double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
            FZ_REQUIRE(len == 0 || fabs(len - 1) < 1e-3, "normals unit or zero");
        }
    }
    geo_mesh_destroy(m);
}

static inline void fz_pn(const geo_mesh *in, fz_bytes *b)
{
    bool finite = fz_mesh_finite(in);
    geo_pn_options o = geo_pn_options_default();
    uint8_t c = fz_u8(b);
    o.level = c % 5; /* 0 is out of range: refused */
    o.linear_normals = (c & 8) != 0;
    o.no_normals = (c & 16) != 0;
    if (c & 32)
        o.max_vertices = 1 + fz_u8(b) * 4u;
    geo_mesh *out = NULL;
    geo_pn_stats st;
    geo_status s = geo_pn_tessellate(in, &o, &out, &st);
    if (fz_outcome(s, out, finite, "geo_pn_tessellate")) {
        FZ_REQUIRE(o.level >= 1, "level 0 is refused");
        FZ_REQUIRE(st.vertices == out->vertex_count && st.faces == out->face_count, "stats count the result");
        FZ_REQUIRE(o.max_vertices == 0 || out->vertex_count <= o.max_vertices, "the vertex bound holds");
    }
    geo_mesh_destroy(out);
}

static inline void fz_subdivide(const geo_mesh *in, fz_bytes *b, unsigned flags)
{
    bool finite = fz_mesh_finite(in);
    for (int backend = GEO_SUBDIVISION_BUILTIN; backend <= GEO_SUBDIVISION_OPENSUBDIV; backend++) {
        if (backend == GEO_SUBDIVISION_OPENSUBDIV && !(flags & FZ_PEERS))
            continue;
        geo_subdivide_options o = geo_subdivide_options_default();
        uint8_t c = fz_u8(b);
        o.scheme = (geo_subdivision_scheme)(c & 1);
        o.level = (c >> 1) % 3; /* 0 is out of range: refused */
        o.limit = (c & 8) != 0;
        o.backend = (geo_subdivision_backend)backend;
        if (c & 16)
            o.max_faces = 1 + fz_u8(b) * 8u;
        geo_mesh *out = NULL;
        geo_subdivide_stats st;
        geo_status s = geo_mesh_subdivide(in, &o, &out, &st);
        if (backend == GEO_SUBDIVISION_OPENSUBDIV && !geo_opensubdiv_available())
            FZ_REQUIRE(s != GEO_OK, "a missing backend says so");
        if (fz_outcome(s, out, finite, geo_subdivision_backend_name(o.backend))) {
            FZ_REQUIRE(o.level >= 1, "level 0 is refused");
            FZ_REQUIRE(o.max_faces == 0 || out->face_count <= o.max_faces, "the face bound holds");
            FZ_REQUIRE(st.faces == out->face_count, "stats count the result");
        }
        geo_mesh_destroy(out);
    }
}

static inline void fz_patches(fz_bytes *b)
{
    uint8_t c = fz_u8(b);
    uint32_t count = 1 + c % 3;
    float scale = fz_scale(fz_u8(b));
    geo_patch_set *set = NULL;
    FZ_REQUIRE(geo_patch_set_create(NULL, count, &set) == GEO_OK, "a patch set");
    bool finite = true;
    for (uint32_t i = 0; i < count * 48; i++) {
        /* shared or collapsed edges: copy an earlier control point now and then */
        uint8_t how = fz_u8(b);
        if (i >= 3 && how < 64)
            set->control[i] = set->control[i - 3 * (1 + how % (i / 3 < 16 ? i / 3 : 16))];
        else
            set->control[i] = fz_coord(b, scale);
        finite = finite && isfinite(set->control[i]);
    }
    geo_tessellate_options o = geo_tessellate_options_default();
    uint8_t d = fz_u8(b);
    o.level = d % 9; /* 0 is out of range: refused */
    o.tolerance = d & 16 ? fz_u8(b) / 256.0 : 0.0;
    o.method = (geo_eval_method)(fz_u8(b) % 4);
    o.no_normals = (d & 32) != 0;
    o.uvs = (d & 64) != 0;
    uint8_t e = fz_u8(b);
    o.no_weld = e & 1;
    o.quads = (e & 2) != 0;
    o.flip = (e & 4) != 0;
    if (e & 8)
        o.max_vertices = 1 + fz_u8(b) * 2u;
    geo_mesh *out = NULL;
    geo_tessellate_stats st;
    geo_status s = geo_patch_set_tessellate(set, &o, &out, &st);
    if (fz_outcome(s, out, finite, "geo_patch_set_tessellate")) {
        FZ_REQUIRE(o.level >= 1 || o.tolerance > 0, "level 0 is refused");
        FZ_REQUIRE(o.max_vertices == 0 || out->vertex_count <= o.max_vertices, "the vertex bound holds");
        FZ_REQUIRE(st.vertices == out->vertex_count && st.faces == out->face_count, "stats count the result");
    }
    geo_mesh_destroy(out);
    geo_patch_set_destroy(set);
}

/* ---- the targets --------------------------------------------------------- */

static inline void fz_target_simplify(const uint8_t *data, size_t size)
{
    fz_bytes b = {data, size, 0};
    uint8_t head = fz_u8(&b);
    geo_mesh *m = fz_mesh(&b, (head & 1) != 0);
    fz_simplify(m, &b, FZ_PEERS | FZ_ONLY((head >> 1) % 5));
    geo_mesh_destroy(m);
}

static inline void fz_target_uv(const uint8_t *data, size_t size)
{
    fz_bytes b = {data, size, 0};
    uint8_t head = fz_u8(&b);
    geo_mesh *m = fz_mesh(&b, (head & 1) != 0);
    fz_uv(m, &b, FZ_PEERS | FZ_ONLY((head >> 1) % 7));
    geo_mesh_destroy(m);
}

static inline void fz_target_csg(const uint8_t *data, size_t size)
{
    fz_bytes b = {data, size, 0};
    uint8_t head = fz_u8(&b);
    bool polygons = (head & 1) != 0;
    geo_mesh *a = fz_mesh(&b, polygons);
    geo_mesh *other = fz_mesh(&b, polygons);
    fz_csg(a, other, &b, FZ_PEERS | FZ_ONLY((head >> 1) % 4));
    geo_mesh_destroy(other);
    geo_mesh_destroy(a);
}

static inline void fz_target_triangulate(const uint8_t *data, size_t size)
{
    fz_bytes b = {data, size, 0};
    if (fz_u8(&b) & 1) {
        fz_polygon2d(&b, FZ_PEERS);
    } else {
        geo_mesh *m = fz_mesh(&b, true);
        fz_mesh_triangulate(m, &b, FZ_PEERS);
        geo_mesh_destroy(m);
    }
}

static inline void fz_target_surface(const uint8_t *data, size_t size)
{
    fz_bytes b = {data, size, 0};
    uint8_t which = fz_u8(&b);
    if (which % 4 == 3) {
        fz_patches(&b);
        return;
    }
    geo_mesh *m = fz_mesh(&b, which % 4 == 2);
    unsigned only = (which >> 2) % 4; /* 0: all three */
    if (only == 0 || only == 1)
        fz_normals(m, &b);
    if (only == 0 || only == 2)
        fz_pn(m, &b);
    if (only == 0 || only == 3)
        fz_subdivide(m, &b, FZ_PEERS);
    geo_mesh_destroy(m);
}

/* The harness a regression file's extension names ("simplify", "uv", "csg",
 * "triangulate", "surface"), or NULL. */
typedef void (*fz_target_fn)(const uint8_t *data, size_t size);
static inline fz_target_fn fz_target_by_name(const char *name)
{
    static const struct {
        const char *name;
        fz_target_fn fn;
    } targets[] = {{"simplify", fz_target_simplify},
                   {"uv", fz_target_uv},
                   {"csg", fz_target_csg},
                   {"triangulate", fz_target_triangulate},
                   {"surface", fz_target_surface}};
    for (size_t i = 0; i < sizeof targets / sizeof targets[0]; i++)
        if (strcmp(targets[i].name, name) == 0)
            return targets[i].fn;
    return NULL;
}

#endif /* GEO_FUZZ_ALGO_HARNESS_H */
