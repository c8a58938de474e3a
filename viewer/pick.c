/* Ray casting for picking (§6.9.1), through a bounding-volume hierarchy.
 *
 * The hierarchy splits the triangles' centroids at the median of the
 * longest axis, down to leaves of a few triangles: O(n log n) to build,
 * always balanced (so the traversal stack depth is bounded by the tree's
 * height), and good enough for one ray per click. The traversal visits the
 * nearer child first and prunes boxes farther than the best hit so far. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geo/core.h"
#include "geo/polygon.h"
#include "geo/vecmath.h"
#include "pick.h"

enum { LEAF_SIZE = 4, STACK_DEPTH = 96 };

typedef struct pick_node {
    float lo[3], hi[3];
    /* Leaves: triangles [first, first + count); inner nodes (count 0): children first, first + 1. */
    uint32_t first, count;
} pick_node;

struct geo_pick {
    const geo_mesh *mesh;
    uint32_t *corners;   /* 3 per triangle, in hierarchy order */
    uint32_t *faces;     /* mesh face per triangle */
    pick_node *nodes;
    uint32_t node_count;
    size_t triangle_count;
};

typedef struct build_item {
    float centroid[3];
    uint32_t triangle;
} build_item;

static void triangle_bounds(const geo_pick *p, size_t t, float lo[3], float hi[3])
{
    const float *pos = p->mesh->positions;
    for (int k = 0; k < 3; k++) {
        lo[k] = FLT_MAX;
        hi[k] = -FLT_MAX;
    }
    for (int c = 0; c < 3; c++) {
        const float *x = pos + 3 * (size_t)p->corners[3 * t + c];
        for (int k = 0; k < 3; k++) {
            lo[k] = fminf(lo[k], x[k]);
            hi[k] = fmaxf(hi[k], x[k]);
        }
    }
}

/* Quickselect with a three-way partition (so runs of equal keys, common in
 * grid-like meshes, always make progress): items[lo..hi) end up ordered so
 * that the element at `nth` is where a full sort along `axis` would put it. */
static void select_nth(build_item *items, size_t lo, size_t hi, size_t nth, int axis)
{
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        /* Median of three as the pivot keeps sorted input (scan order) linear. */
        float a = items[lo].centroid[axis], b = items[mid].centroid[axis], c = items[hi - 1].centroid[axis];
        float pivot = a < b ? (b < c ? b : (a < c ? c : a)) : (a < c ? a : (b < c ? c : b));
        size_t lt = lo, i = lo, gt = hi;
        while (i < gt) {
            float x = items[i].centroid[axis];
            if (x < pivot) {
                build_item tmp = items[lt];
                items[lt++] = items[i];
                items[i++] = tmp;
            } else if (x > pivot) {
                build_item tmp = items[--gt];
                items[gt] = items[i];
                items[i] = tmp;
            } else {
                i++;
            }
        }
        /* [lo, lt) < pivot == [lt, gt) < [gt, hi); the middle holds the pivot itself. */
        if (nth < lt)
            hi = lt;
        else if (nth >= gt)
            lo = gt;
        else
            return;
    }
}

geo_status geo_pick_create(const geo_mesh *mesh, geo_pick **out)
{
    *out = NULL;
    size_t triangles = 0;
    for (uint32_t f = 0; f < mesh->face_count; f++) {
        uint32_t n = geo_mesh_face_size(mesh, f);
        if (n >= 3)
            triangles += n - 2;
    }
    if (triangles > (size_t)UINT32_MAX / 2)
        return geo_fail(GEO_ERR_LIMIT, "pick: %zu triangles exceed the hierarchy's index range", triangles);
    geo_pick *p = calloc(1, sizeof *p);
    if (!p)
        return geo_fail_oom();
    p->mesh = mesh;
    p->triangle_count = triangles;
    /* A balanced tree with leaves of >= LEAF_SIZE/2 triangles has fewer than 2n/(LEAF_SIZE/2) nodes. */
    size_t max_nodes = 2 * (triangles / (LEAF_SIZE / 2) + 1);
    uint32_t *corners = malloc(triangles * 3 * sizeof *corners + 1);
    uint32_t *faces = malloc(triangles * sizeof *faces + 1);
    build_item *items = malloc(triangles * sizeof *items + 1);
    p->nodes = malloc(max_nodes * sizeof *p->nodes);
    if (!corners || !faces || !items || !p->nodes) {
        free(corners);
        free(faces);
        free(items);
        geo_pick_destroy(p);
        return geo_fail_oom();
    }
    const float *pos = mesh->positions;
    size_t t = 0;
    for (uint32_t f = 0; f < mesh->face_count; f++) {
        const uint32_t *c = geo_mesh_face(mesh, f);
        uint32_t n = geo_mesh_face_size(mesh, f);
        for (uint32_t i = 1; i + 1 < n; i++, t++) {
            const uint32_t tri[3] = {c[0], c[i], c[i + 1]};
            for (int k = 0; k < 3; k++) {
                const float *a = pos + 3 * (size_t)tri[0], *b = pos + 3 * (size_t)tri[1], *d = pos + 3 * (size_t)tri[2];
                items[t].centroid[k] = (a[k] + b[k] + d[k]) * (1.0f / 3.0f);
            }
            items[t].triangle = (uint32_t)t;
            memcpy(corners + 3 * t, tri, sizeof tri);
            faces[t] = f;
        }
    }
    /* Build top-down with an explicit work list of (node, first, count). */
    typedef struct span {
        uint32_t node;
        size_t first, count;
    } span;
    span *work = malloc((max_nodes + 1) * sizeof *work);
    if (!work) {
        free(corners);
        free(faces);
        free(items);
        geo_pick_destroy(p);
        return geo_fail_oom();
    }
    size_t top = 0;
    p->node_count = 1;
    work[top++] = (span){0, 0, triangles};
    while (top > 0) {
        span s = work[--top];
        pick_node *nd = &p->nodes[s.node];
        float clo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, chi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
        for (size_t i = s.first; i < s.first + s.count; i++)
            for (int k = 0; k < 3; k++) {
                clo[k] = fminf(clo[k], items[i].centroid[k]);
                chi[k] = fmaxf(chi[k], items[i].centroid[k]);
            }
        int axis = 0;
        for (int k = 1; k < 3; k++)
            if (chi[k] - clo[k] > chi[axis] - clo[axis])
                axis = k;
        if (s.count <= LEAF_SIZE || !(chi[axis] > clo[axis])) {
            /* Coincident centroids cannot be split by position: keep them in one leaf. */
            nd->first = (uint32_t)s.first;
            nd->count = (uint32_t)s.count;
            continue;
        }
        size_t half = s.count / 2;
        select_nth(items, s.first, s.first + s.count, s.first + half, axis);
        nd->first = p->node_count;
        nd->count = 0;
        p->node_count += 2;
        work[top++] = (span){nd->first, s.first, half};
        work[top++] = (span){nd->first + 1, s.first + half, s.count - half};
    }
    free(work);
    /* Triangles in leaf order, so a leaf reads a contiguous run. */
    p->corners = malloc(triangles * 3 * sizeof *p->corners + 1);
    p->faces = malloc(triangles * sizeof *p->faces + 1);
    if (!p->corners || !p->faces) {
        free(corners);
        free(faces);
        free(items);
        geo_pick_destroy(p);
        return geo_fail_oom();
    }
    for (size_t i = 0; i < triangles; i++) {
        uint32_t src = items[i].triangle;
        memcpy(p->corners + 3 * i, corners + 3 * (size_t)src, 3 * sizeof *corners);
        p->faces[i] = faces[src];
    }
    free(corners);
    free(faces);
    free(items);
    /* Boxes bottom up: children always have larger indices than their parent. */
    for (uint32_t n = p->node_count; n-- > 0;) {
        pick_node *nd = &p->nodes[n];
        for (int k = 0; k < 3; k++) {
            nd->lo[k] = FLT_MAX;
            nd->hi[k] = -FLT_MAX;
        }
        if (nd->count) {
            for (uint32_t i = nd->first; i < nd->first + nd->count; i++) {
                float lo[3], hi[3];
                triangle_bounds(p, i, lo, hi);
                for (int k = 0; k < 3; k++) {
                    nd->lo[k] = fminf(nd->lo[k], lo[k]);
                    nd->hi[k] = fmaxf(nd->hi[k], hi[k]);
                }
            }
        } else if (p->node_count > 1) {
            for (int c = 0; c < 2; c++) {
                const pick_node *ch = &p->nodes[nd->first + (uint32_t)c];
                for (int k = 0; k < 3; k++) {
                    nd->lo[k] = fminf(nd->lo[k], ch->lo[k]);
                    nd->hi[k] = fmaxf(nd->hi[k], ch->hi[k]);
                }
            }
        }
    }
    *out = p;
    return GEO_OK;
}

void geo_pick_destroy(geo_pick *p)
{
    if (!p)
        return;
    free(p->corners);
    free(p->faces);
    free(p->nodes);
    free(p);
}

/* Slab test: the entry distance of the ray into the box, or +inf on a miss
 * (or when the box starts beyond `limit`). */
static double box_entry(const pick_node *n, const double o[3], const double inv[3], double limit)
{
    double t0 = 0.0, t1 = limit;
    for (int k = 0; k < 3; k++) {
        double a = ((double)n->lo[k] - o[k]) * inv[k], b = ((double)n->hi[k] - o[k]) * inv[k];
        if (a > b) {
            double tmp = a;
            a = b;
            b = tmp;
        }
        /* NaN from 0 * inf (origin on a slab plane, axis-parallel ray) must not reject. */
        if (a > t0)
            t0 = a;
        if (b < t1)
            t1 = b;
        if (t0 > t1)
            return INFINITY;
    }
    return t0;
}

bool geo_pick_ray(const geo_pick *p, const double origin[3], const double dir_in[3], bool cull_back,
                  geo_pick_hit *hit)
{
    double len = geo_d3_length(dir_in);
    if (!(len > 0.0) || !isfinite(len) || p->triangle_count == 0)
        return false;
    const double dir[3] = {dir_in[0] / len, dir_in[1] / len, dir_in[2] / len};
    double inv[3];
    for (int k = 0; k < 3; k++)
        inv[k] = dir[k] != 0.0 ? 1.0 / dir[k] : (dir[k] < 0.0 || signbit(dir[k]) ? -INFINITY : INFINITY);
    const float *pos = p->mesh->positions;
    double best = INFINITY, best_u = 0, best_v = 0;
    size_t best_tri = 0;
    bool found = false;
    uint32_t stack[STACK_DEPTH];
    int top = 0;
    if (box_entry(&p->nodes[0], origin, inv, best) == INFINITY)
        return false;
    stack[top++] = 0;
    while (top > 0) {
        const pick_node *n = &p->nodes[stack[--top]];
        if (box_entry(n, origin, inv, best) == INFINITY)
            continue;
        if (n->count == 0) {
            uint32_t a = n->first, b = n->first + 1;
            double ta = box_entry(&p->nodes[a], origin, inv, best), tb = box_entry(&p->nodes[b], origin, inv, best);
            /* Push the farther child first so the nearer one is searched first. */
            if (ta > tb) {
                uint32_t tmp = a;
                a = b;
                b = tmp;
                double tt = ta;
                ta = tb;
                tb = tt;
            }
            if (tb != INFINITY && top < STACK_DEPTH)
                stack[top++] = b;
            if (ta != INFINITY && top < STACK_DEPTH)
                stack[top++] = a;
            continue;
        }
        for (uint32_t i = n->first; i < n->first + n->count; i++) {
            double v[3][3];
            for (int c = 0; c < 3; c++)
                for (int k = 0; k < 3; k++)
                    v[c][k] = pos[3 * (size_t)p->corners[3 * (size_t)i + (size_t)c] + (size_t)k];
            if (cull_back) {
                /* Counter-clockwise front faces: the normal must point back along the ray. */
                double e1[3], e2[3];
                for (int k = 0; k < 3; k++) {
                    e1[k] = v[1][k] - v[0][k];
                    e2[k] = v[2][k] - v[0][k];
                }
                double nx = e1[1] * e2[2] - e1[2] * e2[1], ny = e1[2] * e2[0] - e1[0] * e2[2],
                       nz = e1[0] * e2[1] - e1[1] * e2[0];
                if (nx * dir[0] + ny * dir[1] + nz * dir[2] >= 0.0)
                    continue;
            }
            double t, u, w;
            if (geo_ray_triangle_intersect(origin, dir, v[0], v[1], v[2], &t, &u, &w) && t >= 0.0 && t < best) {
                best = t;
                best_u = u;
                best_v = w;
                best_tri = i;
                found = true;
            }
        }
    }
    if (!found)
        return false;
    hit->face = p->faces[best_tri];
    memcpy(hit->corners, p->corners + 3 * best_tri, sizeof hit->corners);
    hit->barycentric[0] = 1.0 - best_u - best_v;
    hit->barycentric[1] = best_u;
    hit->barycentric[2] = best_v;
    for (int k = 0; k < 3; k++) {
        hit->position[k] = 0.0;
        for (int c = 0; c < 3; c++)
            hit->position[k] += hit->barycentric[c] * pos[3 * (size_t)hit->corners[c] + (size_t)k];
    }
    hit->distance = best;
    return true;
}

/* Gauss-Jordan with partial pivoting on a column-major 4x4. */
static bool invert4(const double m[16], double out[16])
{
    double a[4][8];
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++) {
            a[r][c] = m[c * 4 + r];
            a[r][c + 4] = r == c;
        }
    for (int c = 0; c < 4; c++) {
        int pivot = c;
        for (int r = c + 1; r < 4; r++)
            if (fabs(a[r][c]) > fabs(a[pivot][c]))
                pivot = r;
        if (!(fabs(a[pivot][c]) > 1e-300))
            return false;
        if (pivot != c)
            for (int k = 0; k < 8; k++) {
                double tmp = a[c][k];
                a[c][k] = a[pivot][k];
                a[pivot][k] = tmp;
            }
        double s = 1.0 / a[c][c];
        for (int k = 0; k < 8; k++)
            a[c][k] *= s;
        for (int r = 0; r < 4; r++)
            if (r != c && a[r][c] != 0.0) {
                double f = a[r][c];
                for (int k = 0; k < 8; k++)
                    a[r][k] -= f * a[c][k];
            }
    }
    for (int r = 0; r < 4; r++)
        for (int c = 0; c < 4; c++)
            out[c * 4 + r] = a[r][c + 4];
    return true;
}

bool geo_pick_unproject(const float model_view[16], const float projection[16], double width, double height,
                        double x, double y, double origin[3], double dir[3])
{
    if (!(width > 0.0) || !(height > 0.0))
        return false;
    double pv[16], inv[16];
    for (int c = 0; c < 4; c++)
        for (int r = 0; r < 4; r++) {
            double s = 0.0;
            for (int k = 0; k < 4; k++)
                s += (double)projection[k * 4 + r] * (double)model_view[c * 4 + k];
            pv[c * 4 + r] = s;
        }
    if (!invert4(pv, inv))
        return false;
    /* Window to normalised device coordinates: y grows downwards in the window. */
    double nx = 2.0 * x / width - 1.0, ny = 1.0 - 2.0 * y / height;
    double ends[2][3];
    for (int e = 0; e < 2; e++) {
        double clip[4] = {nx, ny, e ? 1.0 : -1.0, 1.0}, h[4];
        for (int r = 0; r < 4; r++) {
            h[r] = 0.0;
            for (int k = 0; k < 4; k++)
                h[r] += inv[k * 4 + r] * clip[k];
        }
        if (!(fabs(h[3]) > 1e-300))
            return false;
        for (int k = 0; k < 3; k++)
            ends[e][k] = h[k] / h[3];
    }
    for (int k = 0; k < 3; k++) {
        origin[k] = ends[0][k];
        dir[k] = ends[1][k] - ends[0][k];
    }
    return true;
}
