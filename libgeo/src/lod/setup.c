/* Set-up of the simplifier's state (book §13.8): the source copied and
 * fan-triangulated, corner lists, the bounding box, attribute channels, face
 * and boundary quadrics, and the vertices that never move (non-manifold,
 * seams, and with lock_border the boundary). Every array comes from the
 * source mesh's allocator. */
#include <stdlib.h>
#include <string.h>

#include "internal/error.h"
#include "lod/lod_options.h"
#include "lod/lod_state.h"

/* Zeroed memory from the state's allocator (the C library's calloc without
 * one, which gets fresh pages zeroed for free). */
static void *lod_calloc(const lod *s, size_t bytes)
{
    if (!s->allocator)
        return calloc(1, bytes ? bytes : 1);
    void *p = geo_alloc(s->allocator, bytes);
    if (p)
        memset(p, 0, bytes);
    return p;
}

void geo_lod_free(lod *s)
{
    const geo_allocator *a = s->allocator;
    size_t nv = s->cap_v, nt = s->cap_t;
    geo_free(a, s->pos, (nv * 3 + 1) * sizeof *s->pos);
    geo_free(a, s->normals, nv * 3 * sizeof(float));
    geo_free(a, s->uvs, nv * 2 * sizeof(float));
    geo_free(a, s->colors, nv * 4 * sizeof(float));
    geo_free(a, s->tri, nt * 3 * sizeof *s->tri);
    geo_free(a, s->tri_face, nt * sizeof *s->tri_face);
    geo_free(a, s->q, nv * sizeof *s->q);
    geo_free(a, s->area_normal, (nv * 3 + 1) * sizeof *s->area_normal);
    geo_free(a, s->first_corner, nv * sizeof *s->first_corner);
    geo_free(a, s->next_corner, nt * 3 * sizeof *s->next_corner);
    geo_free(a, s->touched, nv * sizeof *s->touched);
    geo_free(a, s->corner_cost, nt * 3 * sizeof *s->corner_cost);
    geo_free(a, s->corner_refused, nt * 3 * sizeof *s->corner_refused);
    geo_free(a, s->ring_touched, nv * sizeof *s->ring_touched);
    geo_free(a, s->mark, nv * sizeof *s->mark);
    geo_free(a, s->locked, nv);
    geo_free(a, s->border, nv);
    geo_free(a, s->dead, nv);
    geo_free(a, s->records, ((size_t)s->nv + 1) * sizeof *s->records);
    geo_free(a, s->grid, s->grid_bytes);
    geo_free(a, s->grid_corner, s->grid_corner_bytes);
    geo_free(a, s->attr_q, nv * s->attr_stride * sizeof *s->attr_q);
    geo_free(a, s->remap, nv * sizeof *s->remap);
    geo_free(a, s->wedge, nv * sizeof *s->wedge);
}

/* LSD radix sort of 64-bit keys on bits [lo, hi), 11 bits a pass: edge
 * lists of big meshes sort several times faster than with qsort. */
static bool radix_sort(uint64_t *keys, size_t n, int lo, int hi, uint64_t *tmp)
{
    if (n < 2)
        return true;
    uint64_t *from = keys, *to = tmp;
    for (int shift = lo; shift < hi; shift += LOD_RADIX_BITS) {
        size_t count[LOD_RADIX_SIZE + 1] = {0};
        for (size_t i = 0; i < n; i++)
            count[((from[i] >> shift) & LOD_RADIX_MASK) + 1]++;
        if (count[((from[0] >> shift) & LOD_RADIX_MASK) + 1] == n)
            continue; /* this digit is the same everywhere */
        for (int i = 0; i < LOD_RADIX_SIZE; i++)
            count[i + 1] += count[i];
        for (size_t i = 0; i < n; i++)
            to[count[(from[i] >> shift) & LOD_RADIX_MASK]++] = from[i];
        uint64_t *t = from;
        from = to;
        to = t;
    }
    if (from != keys)
        memcpy(keys, from, n * sizeof *keys);
    return true;
}

/* The vertices that share a position (Hoppe's wedges: texture, normal and
 * colour seams split a vertex): remap[v] is the lowest-index vertex at v's
 * position and wedge[] links the vertices of one position in a cycle. NULL
 * arrays when every position has one vertex. */
static geo_status build_position_remap(lod *s)
{
    uint32_t n = s->nv;
    size_t bytes = (size_t)(n ? n : 1) * sizeof(uint64_t);
    uint64_t *hash = geo_alloc(s->allocator, bytes);
    uint64_t *tmp = geo_alloc(s->allocator, bytes);
    if (!hash || !tmp) {
        geo_free(s->allocator, hash, bytes);
        geo_free(s->allocator, tmp, bytes);
        return geo_fail_oom();
    }
    /* Sort vertex ids by a hash of their position bits, then compare runs exactly. */
    for (uint32_t v = 0; v < n; v++) {
        uint32_t bits[3];
        memcpy(bits, s->pos + (size_t)v * 3, sizeof bits);
        uint64_t h = LOD_FNV_OFFSET;
        for (int k = 0; k < 3; k++)
            h = (h ^ (bits[k] == 0x80000000u ? 0 : bits[k])) * LOD_FNV_PRIME;
        hash[v] = (h & ~0xffffffffull) | v; /* 32 hash bits + the id: sort once */
    }
    radix_sort(hash, n, 32, 64, tmp);
    geo_free(s->allocator, tmp, bytes);
    geo_status st = GEO_OK;
    for (uint32_t i = 0; i < n && !st;) {
        uint32_t j = i + 1;
        while (j < n && (hash[j] >> 32) == (hash[i] >> 32))
            j++;
        /* Within a run ids ascend (the sort is stable), so the first match is the lowest index. */
        for (uint32_t x = i; x < j; x++)
            for (uint32_t y = x + 1; y < j; y++) {
                uint32_t a = (uint32_t)hash[x], b = (uint32_t)hash[y];
                const float *p = s->pos + (size_t)a * 3, *r = s->pos + (size_t)b * 3;
                if (p[0] != r[0] || p[1] != r[1] || p[2] != r[2])
                    continue;
                if (!s->remap) {
                    s->remap = geo_alloc(s->allocator, s->cap_v * sizeof *s->remap);
                    s->wedge = geo_alloc(s->allocator, s->cap_v * sizeof *s->wedge);
                    if (!s->remap || !s->wedge) {
                        st = geo_fail_oom();
                        break;
                    }
                    for (uint32_t v = 0; v < n; v++)
                        s->remap[v] = s->wedge[v] = v;
                }
                if (s->remap[b] != b)
                    continue; /* already in a's cycle through an earlier match */
                s->remap[b] = s->remap[a];
                /* Insert b after the position's first vertex. */
                uint32_t first = s->remap[a];
                s->wedge[b] = s->wedge[first];
                s->wedge[first] = b;
            }
        i = j;
    }
    geo_free(s->allocator, hash, bytes);
    return st;
}

/* The single open edge (one face, in index space) leaving v and the one
 * arriving at it: NONE when there is none, v itself when there are several. */
static void open_edges(const lod *s, uint32_t v, uint32_t *out, uint32_t *in)
{
    *out = *in = NONE;
    for (uint32_t c = s->first_corner[v]; c != NONE; c = s->next_corner[c]) {
        uint32_t t = c / 3, j = c - t * 3;
        uint32_t next = s->tri[t * 3 + next_in_tri[j]], prev = s->tri[t * 3 + prev_in_tri[j]];
        if (geo_lod_is_boundary_edge(s, v, next))
            *out = *out == NONE ? next : v;
        if (geo_lod_is_boundary_edge(s, prev, v))
            *in = *in == NONE ? prev : v;
    }
}

/* The kind of every vertex that shares its position (meshoptimizer's
 * classifyVertices, Hoppe's wedges): a position with exactly two wedges,
 * each with one open edge in and one out whose far ends pair up by
 * position, is a seam (LOD_SEAM: it moves only along the seam, with its
 * twin); anything else shared (junctions and end points of seams, more
 * wedges, cuts that do not pair) never moves (LOD_LOCKED). Normal and
 * colour creases, and material boundaries whose faces do not share
 * vertices, split vertices the same way and are seams too (material
 * boundaries over shared vertices: classify_material_boundaries). */
static void classify_vertices(lod *s)
{
    for (uint32_t v = 0; v < s->nv; v++) {
        if (s->remap[v] != v || s->wedge[v] == v)
            continue; /* each position once, from its first vertex; alone at its position: free */
        uint32_t w = s->wedge[v];
        uint8_t kind = LOD_LOCKED;
        if (s->wedge[w] == v) {
            uint32_t ov, iv, ow, iw;
            open_edges(s, v, &ov, &iv);
            open_edges(s, w, &ow, &iw);
            bool single = ov != NONE && ov != v && iv != NONE && iv != v && ow != NONE && ow != w && iw != NONE &&
                          iw != w;
            if (single && s->remap[iv] == s->remap[ow] && s->remap[ov] == s->remap[iw] &&
                s->remap[iv] != s->remap[ov])
                kind = LOD_SEAM;
        }
        uint32_t x = v;
        do {
            s->locked[x] = kind;
            x = s->wedge[x];
        } while (x != v);
    }
}

/* A boundary constraint plane (Garland and Heckbert): through edge (a, b),
 * perpendicular to its face t, so that moving the line the edge lies on
 * costs what moving the surface would. */
static void add_edge_plane(lod *s, uint32_t a, uint32_t b, uint32_t t)
{
    const uint32_t *x = s->tri + (size_t)t * 3;
    uint32_t other = x[0] != a && x[0] != b ? x[0] : (x[1] != a && x[1] != b ? x[1] : x[2]);
    const float *pa = s->pos + (size_t)a * 3, *pb = s->pos + (size_t)b * 3;
    const float *pc = s->pos + (size_t)other * 3;
    double e[3] = {(double)pb[0] - pa[0], (double)pb[1] - pa[1], (double)pb[2] - pa[2]};
    double f[3] = {(double)pc[0] - pa[0], (double)pc[1] - pa[1], (double)pc[2] - pa[2]};
    double n[3] = {e[1] * f[2] - e[2] * f[1], e[2] * f[0] - e[0] * f[2], e[0] * f[1] - e[1] * f[0]};
    double m[3] = {e[1] * n[2] - e[2] * n[1], e[2] * n[0] - e[0] * n[2], e[0] * n[1] - e[1] * n[0]};
    double len = sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    if (len == 0)
        return;
    for (int i = 0; i < 3; i++)
        m[i] /= len;
    double d = -(m[0] * pa[0] + m[1] * pa[1] + m[2] * pa[2]);
    double w = s->opt.border_weight * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    quadric_add_plane(&s->q[a], m[0], m[1], m[2], d, w);
    quadric_add_plane(&s->q[b], m[0], m[1], m[2], d, w);
}

/* Vertices whose faces have different materials, as on a boundary between
 * materials that share its vertices (where they do not, the boundary is a
 * seam): inside a boundary between two materials (two boundary edges, not
 * on the border) a vertex moves only along it (LOD_MATERIAL); junctions of
 * more materials, ends on the border and seam vertices there never move. */
static void classify_material_boundaries(lod *s)
{
    for (uint32_t v = 0; v < s->nv; v++) {
        uint32_t first = GEO_NO_MATERIAL, second = GEO_NO_MATERIAL, kinds = 0, edge_ends = 0;
        for (uint32_t c = s->first_corner[v]; c != NONE; c = s->next_corner[c]) {
            if (s->tri[c / 3 * 3] == NONE)
                continue;
            uint32_t m = tri_material(s, c / 3);
            if (kinds == 0)
                first = m, kinds = 1;
            else if (kinds == 1 && m != first)
                second = m, kinds = 2;
            else if (kinds == 2 && m != first && m != second)
                kinds = 3; /* a junction: the count need go no further */
        }
        if (kinds < 2)
            continue; /* most vertices: inside one material, no boundary edge at them */
        for (uint32_t c = s->first_corner[v]; c != NONE; c = s->next_corner[c]) {
            uint32_t t = c / 3, j = c - t * 3;
            if (s->tri[t * 3] == NONE)
                continue;
            /* A boundary edge meets v in both its faces: once as the next
             * corner, once as the previous. */
            uint32_t u = s->tri[t * 3 + next_in_tri[j]];
            bool out = geo_lod_is_material_edge(s, v, u);
            edge_ends += out + geo_lod_is_material_edge(s, v, s->tri[t * 3 + prev_in_tri[j]]);
            if (out && u > v)
                add_edge_plane(s, v, u, t); /* each edge once: from its lower end, in the face it leaves that end in */
        }
        if (s->locked[v] == LOD_LOCKED)
            continue;
        if (s->locked[v] == LOD_SEAM) {
            uint32_t x = v;
            do {
                s->locked[x] = LOD_LOCKED;
                x = s->wedge[x];
            } while (x != v);
            continue;
        }
        s->locked[v] = kinds == 2 && edge_ends == 4 && !s->border[v] ? LOD_MATERIAL : LOD_LOCKED;
    }
}

/* Whether the open edge (a, b) is closed by another wedge's face after
 * welding by position (a seam edge, not a boundary). */
static bool welded_closed(const lod *s, uint32_t a, uint32_t b)
{
    if (!s->remap || s->wedge[a] == a || s->wedge[b] == b)
        return false;
    uint32_t rb = s->remap[b];
    for (uint32_t x = s->wedge[a]; x != a; x = s->wedge[x])
        for (uint32_t c = s->first_corner[x]; c != NONE; c = s->next_corner[c]) {
            uint32_t t = c / 3, j = c - t * 3;
            if (s->remap[s->tri[t * 3 + next_in_tri[j]]] == rb || s->remap[s->tri[t * 3 + prev_in_tri[j]]] == rb)
                return true;
        }
    return false;
}

/* The arrays, sized for the source's vertices and fan triangles, and the
 * source's vertex data copied in. */
static geo_status alloc_arrays(lod *s, const geo_mesh *m)
{
    size_t nv = s->cap_v, ntri = s->cap_t;
    /* One float of padding: the orientation test and the four-wide costing load a position 4 wide. */
    s->pos = geo_alloc(s->allocator, (nv * 3 + 1) * sizeof *s->pos);
    s->tri = geo_alloc(s->allocator, ntri * 3 * sizeof *s->tri);
    if (m->group_count || m->face_materials)
        s->tri_face = geo_alloc(s->allocator, ntri * sizeof *s->tri_face);
    s->q = lod_calloc(s, nv * sizeof *s->q);
    s->area_normal = lod_calloc(s, (nv * 3 + 1) * sizeof *s->area_normal);
    s->first_corner = geo_alloc(s->allocator, nv * sizeof *s->first_corner);
    s->next_corner = geo_alloc(s->allocator, ntri * 3 * sizeof *s->next_corner);
    s->touched = lod_calloc(s, nv * sizeof *s->touched);
    s->corner_cost = geo_alloc(s->allocator, ntri * 3 * sizeof *s->corner_cost);
    s->corner_refused = geo_alloc(s->allocator, ntri * 3 * sizeof *s->corner_refused);
    s->ring_touched = lod_calloc(s, nv * sizeof *s->ring_touched);
    s->mark = lod_calloc(s, nv * sizeof *s->mark);
    s->locked = lod_calloc(s, nv);
    s->border = lod_calloc(s, nv);
    s->dead = lod_calloc(s, nv);
    if (m->normals)
        s->normals = geo_alloc(s->allocator, nv * 3 * sizeof(float));
    if (m->uvs)
        s->uvs = geo_alloc(s->allocator, nv * 2 * sizeof(float));
    if (m->colors)
        s->colors = geo_alloc(s->allocator, nv * 4 * sizeof(float));
    if (s->pos)
        s->pos[nv * 3] = 0;
    if (!s->pos || !s->tri || ((m->group_count || m->face_materials) && !s->tri_face) || !s->q || !s->area_normal || !s->first_corner || !s->next_corner || !s->touched || !s->corner_cost || !s->corner_refused || !s->ring_touched ||
        !s->mark || !s->locked || !s->border || !s->dead || (m->normals && !s->normals) || (m->uvs && !s->uvs) ||
        (m->colors && !s->colors))
        return geo_fail_oom();
    memcpy(s->pos, m->positions, (size_t)s->nv * 3 * sizeof(float));
    if (s->normals)
        memcpy(s->normals, m->normals, (size_t)s->nv * 3 * sizeof(float));
    if (s->uvs)
        memcpy(s->uvs, m->uvs, (size_t)s->nv * 2 * sizeof(float));
    if (s->colors)
        memcpy(s->colors, m->colors, (size_t)s->nv * 4 * sizeof(float));
    return GEO_OK;
}

/* s->uv_stretch_ref: the stretch of a map that is isometric up to scale,
 * 2 A3 / A2 for the source's surface area A3 (s->area, which
 * face_quadrics has summed) and uv area A2. */
static void measure_uv_stretch(lod *s)
{
    double area2 = 0; /* twice A2 */
    for (uint32_t t = 0; t < s->nt; t++) {
        const uint32_t *x = s->tri + (size_t)t * 3;
        if (x[0] == NONE)
            continue;
        const float *t0 = s->uvs + (size_t)x[0] * 2, *t1 = s->uvs + (size_t)x[1] * 2, *t2 = s->uvs + (size_t)x[2] * 2;
        area2 += fabs(((double)t1[0] - t0[0]) * ((double)t2[1] - t0[1]) - ((double)t2[0] - t0[0]) * ((double)t1[1] - t0[1]));
    }
    s->uv_stretch_ref = area2 > 0 ? 4 * s->area / area2 : 0;
}

/* Fan-triangulates the source into s->tri (and the source face of each). */
static void fan_triangulate(lod *s, const geo_mesh *m)
{
    uint32_t t = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        for (uint32_t i = 1; i + 1 < geo_mesh_face_size(m, f); i++) {
            uint32_t x = c[0], y = c[i], z = c[i + 1];
            if (x == y || y == z || x == z)
                continue;
            s->tri[t * 3] = x, s->tri[t * 3 + 1] = y, s->tri[t * 3 + 2] = z;
            if (s->tri_face)
                s->tri_face[t] = f;
            t++;
        }
    }
    s->nt = t;
    s->live_tris = t;
}

/* Per-corner cost and refusal caches, and per vertex the list of its corners. */
static void link_corners(lod *s)
{
    /* NaN: not costed yet; NONE (all bits set): not refused. Two loops, so
     * that each is a plain fill. */
    for (size_t c = 0; c < (size_t)s->nt * 3; c++)
        s->corner_cost[c] = NAN;
    memset(s->corner_refused, 0xff, (size_t)s->nt * 3 * sizeof *s->corner_refused);
    /* Corner lists. */
    for (uint32_t v = 0; v < s->nv; v++)
        s->first_corner[v] = NONE;
    /* (Big meshes' vertices lie scattered in memory: the loops over
     * triangles fetch the vertex data a few triangles ahead.) */
    for (uint32_t c = s->nt * 3; c-- > 0;) {
        if (c >= LOD_PREFETCH_CORNERS)
            prefetch(&s->first_corner[s->tri[c - LOD_PREFETCH_CORNERS]]);
        uint32_t v = s->tri[c];
        s->next_corner[c] = s->first_corner[v];
        s->first_corner[v] = c;
    }
}

/* The diagonal as geo_mesh_diagonal gives it, without the bounding sphere
 * geo_mesh_bounds also fits; the box is kept for the source grid. */
static void measure_box(lod *s)
{
    float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    if (s->nv) {
        memcpy(lo, s->pos, sizeof lo);
        memcpy(hi, s->pos, sizeof hi);
    }
    for (uint32_t v = 1; v < s->nv; v++)
        for (int k = 0; k < 3; k++) {
            float x = s->pos[(size_t)v * 3 + k];
            lo[k] = x < lo[k] ? x : lo[k];
            hi[k] = x > hi[k] ? x : hi[k];
        }
    double d = 0;
    for (int k = 0; k < 3; k++) {
        d += ((double)hi[k] - lo[k]) * ((double)hi[k] - lo[k]);
        s->box_lo[k] = lo[k], s->box_hi[k] = hi[k];
    }
    s->diag = sqrt(d);
}

/* The extent of an attribute over the vertices: the largest of its
 * components' ranges (one scale for the kind, so that its error stays
 * isotropic), at least LOD_ATTRIBUTE_RANGE_MIN. */
static double attribute_range(const float *base, uint32_t width, uint32_t nv)
{
    double range = 0;
    for (uint32_t k = 0; k < width && nv; k++) {
        float lo = base[k], hi = base[k];
        for (uint32_t v = 1; v < nv; v++) {
            float x = base[(size_t)v * width + k];
            lo = x < lo ? x : lo;
            hi = x > hi ? x : hi;
        }
        range = (double)hi - lo > range ? (double)hi - lo : range;
    }
    return isfinite(range) && range > LOD_ATTRIBUTE_RANGE_MIN ? range : LOD_ATTRIBUTE_RANGE_MIN;
}

/* Attribute channels that enter the quadric (Hoppe 1999). A weight is
 * relative to the attribute's range: weight 1 counts a change over the
 * whole range (the atlas, a normal turned around) like a distance of the
 * diagonal, whatever the attribute's units. */
static geo_status attribute_channels(lod *s)
{
    size_t nv = s->cap_v;
    const float weights[3] = {s->opt.attribute_weights[0], s->opt.attribute_weights[1],
                              s->opt.attribute_weights[2]};
    float *base[3] = {s->uvs, s->normals, s->colors};
    const uint32_t width[3] = {2, 3, 4};
    for (int kind = 0; kind < 3; kind++) {
        if (!base[kind] || !(weights[kind] > 0) || !isfinite(weights[kind]))
            continue;
        double range = attribute_range(base[kind], width[kind], s->nv);
        for (uint32_t k = 0; k < width[kind]; k++) {
            uint32_t j = s->attr_channels++;
            s->attr_src[j] = base[kind] + k;
            s->attr_step[j] = width[kind];
            s->attr_w[j] = (double)weights[kind] * (s->diag > 0 ? s->diag * s->diag : 1) / (range * range);
        }
        s->attr_normals |= kind == 1;
    }
    if (s->attr_channels) {
        s->attr_stride = s->attr_channels * 4 + 1;
        s->attr_q = lod_calloc(s, nv * s->attr_stride * sizeof *s->attr_q);
        if (!s->attr_q)
            return geo_fail_oom();
    }
    return GEO_OK;
}

/* Face quadrics. Area-weighted planes fit the surface best on average
 * (RMS), but let small features with big normal changes (creases, tips,
 * thin parts: finely tessellated in the source) be cut: their faces carry
 * little area. Down to 1/32 of the input, where the worst distance is
 * made at such features, every face weighs the same (as in Garland and
 * Heckbert's original); coarser results are shaped by the large regions,
 * and there area weights keep folds and big deviations away. The common
 * weight is the mean area, so the costs keep their scale. Attribute
 * errors are area integrals: with them the planes stay area-weighted too,
 * so the user's weights keep their meaning. */
static void face_quadrics(lod *s)
{
    uint64_t goal = geo_lod_target_count(s->opt.target_triangles, s->opt.target_ratio, s->nt);
    double face_weight = 0; /* 0: by area */
    if (goal * LOD_UNIFORM_WEIGHT_DIVISOR > s->nt && !s->attr_channels) {
        for (uint32_t i = 0; i < s->nt; i++) {
            const float *p0 = s->pos + (size_t)s->tri[i * 3] * 3, *p1 = s->pos + (size_t)s->tri[i * 3 + 1] * 3,
                        *p2 = s->pos + (size_t)s->tri[i * 3 + 2] * 3;
            float e1[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
            float e2[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
            float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
            face_weight += 0.5 * sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
        }
        face_weight /= s->nt ? s->nt : 1;
    }
    for (uint32_t i = 0; i < s->nt; i++) {
        for (uint32_t k = 0; i + LOD_PREFETCH_NEAR < s->nt && k < 3; k++) {
            uint32_t ahead = s->tri[(i + LOD_PREFETCH_NEAR) * 3 + k];
            const char *q = (const char *)&s->q[ahead];
            prefetch(q), prefetch(q + LOD_CACHE_LINE), prefetch(s->area_normal + (size_t)ahead * 3);
            prefetch(s->pos + (size_t)ahead * 3);
        }
        const uint32_t v[3] = {s->tri[i * 3], s->tri[i * 3 + 1], s->tri[i * 3 + 2]};
        const float *p0 = s->pos + (size_t)v[0] * 3, *p1 = s->pos + (size_t)v[1] * 3, *p2 = s->pos + (size_t)v[2] * 3;
        double e1[3] = {(double)p1[0] - p0[0], (double)p1[1] - p0[1], (double)p1[2] - p0[2]};
        double e2[3] = {(double)p2[0] - p0[0], (double)p2[1] - p0[1], (double)p2[2] - p0[2]};
        double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (len == 0)
            continue;
        double area = 0.5 * len;
        s->area += area;
        const float half_n[3] = {(float)(0.5 * n[0]), (float)(0.5 * n[1]), (float)(0.5 * n[2])};
        for (int k = 0; k < 3; k++) {
            float *an = s->area_normal + (size_t)v[k] * 3;
            for (int j = 0; j < 3; j++)
                an[j] += half_n[j];
        }
        for (int k = 0; k < 3; k++)
            n[k] /= len;
        double d = -(n[0] * p0[0] + n[1] * p0[1] + n[2] * p0[2]);
        /* One plane quadric, added to each corner (the same terms
         * quadric_add_plane would form three times). */
        quadric plane = {0};
        quadric_add_plane(&plane, n[0], n[1], n[2], d, face_weight > 0 ? face_weight : area);
        for (int k = 0; k < 3; k++)
            quadric_sum(&s->q[v[k]], &s->q[v[k]], &plane);
        if (s->attr_channels)
            geo_lod_attribute_add_face(s, s->tri + (size_t)i * 3, area);
    }
}

/* Edges, from each vertex's corners: an edge used by one triangle is a
 * boundary (constraint plane), by more than two non-manifold (its vertices
 * are locked: the collapse cannot be made safe there). */
static geo_status border_edges(lod *s)
{
    size_t uses_bytes = ((size_t)s->nv + 1) * sizeof(uint32_t);
    uint32_t *uses = geo_alloc(s->allocator, uses_bytes);
    if (!uses)
        return geo_fail_oom();
    for (uint32_t a = 0; a < s->nv; a++) {
        if (a + LOD_PREFETCH_NEAR < s->nv && s->first_corner[a + LOD_PREFETCH_NEAR] != NONE)
            prefetch(s->tri + s->first_corner[a + LOD_PREFETCH_NEAR] / 3 * 3);
        uint32_t tag = ++s->tag;
        /* Neighbours met an odd number of times, and whether one was met
         * thrice: when every edge at a is used twice there is nothing to
         * do, and the second walk is skipped (most vertices of a closed
         * surface). */
        int odd = 0;
        bool over = false;
        for (uint32_t c = s->first_corner[a]; c != NONE; c = s->next_corner[c]) {
            uint32_t t = c / 3, j = c - t * 3;
            uint32_t ends[2] = {s->tri[t * 3 + next_in_tri[j]], s->tri[t * 3 + prev_in_tri[j]]};
            for (int k = 0; k < 2; k++) {
                uint32_t b = ends[k];
                uint32_t count = (s->mark[b] == tag ? uses[b] : 0) + 1; /* first meeting starts the count */
                uses[b] = count;
                odd += (int)(count & 1) * 2 - 1;
                over |= count > 2;
                s->mark[b] = tag;
            }
        }
        if (odd == 0 && !over)
            continue;
        for (uint32_t c = s->first_corner[a]; c != NONE; c = s->next_corner[c]) {
            uint32_t t = c / 3, j = c - t * 3;
            uint32_t ends[2] = {s->tri[t * 3 + next_in_tri[j]], s->tri[t * 3 + prev_in_tri[j]]};
            for (int k = 0; k < 2; k++) {
                uint32_t b = ends[k];
                /* Each edge once, from its lower end: only an edge used once
                 * (boundary) or thrice or more (non-manifold) needs work. */
                if (b < a || s->mark[b] != tag || uses[b] == 2) {
                    s->mark[b] = b < a ? s->mark[b] : 0;
                    continue;
                }
                s->mark[b] = 0;
                if (uses[b] > 2)
                    s->locked[a] = s->locked[b] = LOD_LOCKED;
                if (uses[b] != 1)
                    continue;
                s->border[a] = s->border[b] = 1;
                /* A seam edge is open in index space only: the surface welded
                 * by position goes on, so no boundary plane. (Even a tenth of
                 * a border's weight kept bunny00's cylindrical seam from
                 * shrinking: 294 seam edges, 292 left at 50%, 230 at 10%,
                 * against 210 and 88 without.) */
                if (welded_closed(s, a, b))
                    continue;
                add_edge_plane(s, a, b, t); /* t: the edge's only face at a */
            }
        }
    }
    geo_free(s->allocator, uses, uses_bytes);
    return GEO_OK;
}

/* The state for simplifying m, step by step. */
geo_status geo_lod_init(lod *s, const geo_mesh *m, const geo_lod_options *options, geo_lod_stats *stats)
{
    memset(s, 0, sizeof *s);
    s->src = m;
    s->allocator = m->allocator;
    s->stats = stats;
    geo_status st = geo_mesh_check(m);
    if (!st)
        st = geo_lod_options_resolve(options, 0, false, &s->opt, NULL);
    if (st)
        return st;
    if (s->opt.border_weight <= 0)
        s->opt.border_weight = LOD_BORDER_WEIGHT_DEFAULT;
    uint64_t nt = geo_mesh_triangle_count(m);
    if (nt > UINT32_MAX / 3)
        return geo_fail(GEO_ERR_LIMIT, "simplify: %llu triangles exceed the limit", (unsigned long long)nt);
    s->nv = m->vertex_count;
    s->nt = (uint32_t)nt;
    s->cap_v = s->nv ? s->nv : 1;
    s->cap_t = s->nt ? s->nt : 1;
    if ((st = alloc_arrays(s, m)))
        return st;
    fan_triangulate(s, m);
    if (stats) {
        memset(stats, 0, sizeof *stats);
        stats->triangles_in = nt;
        stats->vertices_in = s->nv;
    }
    link_corners(s);
    measure_box(s);
    if ((st = attribute_channels(s)))
        return st;
    face_quadrics(s);
    /* Vertices sharing a position: seams move in pairs, the rest stays. */
    if (!s->opt.keep_seams_free && (st = build_position_remap(s)))
        return st;
    if (s->remap)
        classify_vertices(s);
    if (s->remap && s->uvs)
        measure_uv_stretch(s);
    if ((st = border_edges(s)))
        return st;
    if (m->face_materials)
        classify_material_boundaries(s);
    if (s->remap)
        for (uint32_t v = 0; v < s->nv; v++) /* a seam vertex with a non-manifold edge locks its twin too */
            if (s->locked[v] == LOD_LOCKED && s->wedge[v] != v)
                for (uint32_t x = s->wedge[v]; x != v; x = s->wedge[x])
                    s->locked[x] = LOD_LOCKED;
    for (uint32_t v = 0; v < s->nv; v++) {
        s->any_seam |= s->locked[v] == LOD_SEAM;
        /* Seam vertices are open in index space only: lock_border leaves them to the seam rules. */
        if (s->opt.lock_border && s->border[v] && s->locked[v] != LOD_SEAM)
            s->locked[v] = LOD_LOCKED;
    }
    if (stats)
        for (uint32_t v = 0; v < s->nv; v++)
            stats->locked_vertices += s->locked[v] == LOD_LOCKED;
    return GEO_OK;
}
