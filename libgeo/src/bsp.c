/* BSP trees (book §12.5–12.6, §13.5) and CSG on solid BSP trees. See
 * geo/bsp.h.
 *
 * One mutable tree structure serves both uses: nodes own a list of the
 * polygons lying in their plane, polygons live in a shared pool with their
 * corners and their own plane. Building is "insert a list of polygons into
 * a (possibly empty) tree", which is also what CSG's final merge needs, and
 * everything that walks the tree uses an explicit stack. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geo/bsp.h"
#include "geo/vecmath.h"
#include "internal/alloc.h"
#include "internal/csg_repair.h"
#include "internal/enum_names.h"
#include "internal/error.h"
#ifdef GEO_HAVE_CGAL
#include "geo/cgal.h"
#endif

typedef struct bsp_poly {
    uint32_t first, count; /* corners in the vertex pool */
    uint32_t source;       /* mesh face */
    geo_plane plane;       /* the polygon's own plane (Newell) */
} bsp_poly;

typedef struct bsp_node {
    geo_plane plane;
    int32_t front, back; /* child nodes, -1 for none */
    uint32_t *polys;     /* polygons in the plane */
    uint32_t count, capacity;
    uint32_t depth;
} bsp_node;

struct geo_bsp {
    geo_poly_vertex *verts;
    size_t vert_count, vert_capacity;
    bsp_poly *polys;
    size_t poly_count, poly_capacity;
    bsp_node *nodes;
    size_t node_count, node_capacity;
    int32_t root;
    double epsilon;
    geo_bsp_options options;
    uint64_t bytes, peak, limit;
    uint32_t splits;
    bool failed;            /* out of memory or over the limit */
    geo_status fail_status;
    /* the fragment list of the finished tree, for geo_bsp_fragment */
    uint32_t *fragments;
    uint32_t fragment_count;
    const geo_allocator *allocator; /* the source mesh's, for every array here and the meshes made */
};

typedef struct id_list {
    uint32_t *v;
    uint32_t n, cap;
} id_list;

/* ---- memory accounting --------------------------------------------------- */

static bool bsp_charge(geo_bsp *b, int64_t delta)
{
    if (delta < 0 && (uint64_t)(-delta) > b->bytes)
        b->bytes = 0;
    else
        b->bytes += (uint64_t)delta;
    if (b->bytes > b->peak)
        b->peak = b->bytes;
    if (b->bytes > b->limit) {
        if (!b->failed)
            b->fail_status = geo_fail(GEO_ERR_LIMIT,
                                      "BSP: fragments would exceed the memory limit of %llu bytes "
                                      "(%zu polygons, %zu nodes so far)",
                                      (unsigned long long)b->limit, b->poly_count, b->node_count);
        b->failed = true;
        return false;
    }
    return true;
}

static bool bsp_grow(geo_bsp *b, void **array, size_t *capacity, size_t needed, size_t elem)
{
    if (needed <= *capacity)
        return true;
    size_t cap = *capacity ? *capacity : 64;
    while (cap < needed)
        cap *= 2;
    if (!bsp_charge(b, (int64_t)((cap - *capacity) * elem)))
        return false;
    void *p = geo_realloc(b->allocator, *array, *capacity * elem, cap * elem);
    if (!p) {
        if (!b->failed)
            b->fail_status = geo_fail_oom();
        b->failed = true;
        return false;
    }
    *array = p;
    *capacity = cap;
    return true;
}

static bool list_push(geo_bsp *b, id_list *l, uint32_t id)
{
    if (l->n == l->cap) {
        uint32_t cap = l->cap ? l->cap * 2 : 8;
        if (!bsp_charge(b, (int64_t)(cap - l->cap) * 4))
            return false;
        uint32_t *v = geo_realloc(b->allocator, l->v, (size_t)l->cap * 4, (size_t)cap * 4);
        if (!v) {
            if (!b->failed)
                b->fail_status = geo_fail_oom();
            b->failed = true;
            return false;
        }
        l->v = v;
        l->cap = cap;
    }
    l->v[l->n++] = id;
    return true;
}

static void list_free(geo_bsp *b, id_list *l)
{
    bsp_charge(b, -(int64_t)l->cap * 4);
    geo_free(b->allocator, l->v, (size_t)l->cap * 4);
    l->v = NULL;
    l->n = l->cap = 0;
}

static bool node_add_poly(geo_bsp *b, bsp_node *n, uint32_t id)
{
    id_list l = {n->polys, n->count, n->capacity};
    bool ok = list_push(b, &l, id);
    n->polys = l.v;
    n->count = l.n;
    n->capacity = l.cap;
    return ok;
}

/* ---- polygons ------------------------------------------------------------ */

static void newell(const geo_poly_vertex *v, uint32_t n, double out[3])
{
    out[0] = out[1] = out[2] = 0;
    for (uint32_t i = 0; i < n; i++) {
        const double *a = v[i].position, *c = v[(i + 1) % n].position;
        out[0] += (a[1] - c[1]) * (a[2] + c[2]);
        out[1] += (a[2] - c[2]) * (a[0] + c[0]);
        out[2] += (a[0] - c[0]) * (a[1] + c[1]);
    }
}

/* Appends a polygon with the given corners; plane NULL: computed. Returns
 * the id, or UINT32_MAX (degenerate polygons are refused there too). */
static uint32_t bsp_add_poly(geo_bsp *b, const geo_poly_vertex *v, uint32_t n, uint32_t source,
                             const geo_plane *plane)
{
    geo_plane pl;
    if (plane) {
        pl = *plane;
    } else {
        double nn[3];
        newell(v, n, nn);
        double len = geo_d3_length(nn);
        if (!(len > 0))
            return UINT32_MAX;
        double c[3] = {0, 0, 0};
        for (uint32_t i = 0; i < n; i++)
            for (int k = 0; k < 3; k++)
                c[k] += v[i].position[k];
        for (int k = 0; k < 3; k++)
            pl.n[k] = nn[k] / len;
        pl.d = -geo_d3_dot(pl.n, c) / n;
    }
    if (!bsp_grow(b, (void **)&b->verts, &b->vert_capacity, b->vert_count + n, sizeof(geo_poly_vertex)) ||
        !bsp_grow(b, (void **)&b->polys, &b->poly_capacity, b->poly_count + 1, sizeof(bsp_poly)))
        return UINT32_MAX;
    bsp_poly *p = &b->polys[b->poly_count];
    p->first = (uint32_t)b->vert_count;
    p->count = n;
    p->source = source;
    p->plane = pl;
    memcpy(b->verts + b->vert_count, v, n * sizeof *v);
    b->vert_count += n;
    return (uint32_t)b->poly_count++;
}

/* Bit set of the sides (GEO_SIDE_FRONT | GEO_SIDE_BACK) the polygon's
 * corners are on; 0 when all are within epsilon of the plane. Corners of a
 * polygon that is not in the plane are judged by their distance within the
 * polygon's plane, as geo_polygon_split does. */
static unsigned classify_poly(const geo_bsp *b, uint32_t id, const geo_plane *plane)
{
    const bsp_poly *p = &b->polys[id];
    const geo_poly_vertex *v = b->verts + p->first;
    bool coplanar = true;
    for (uint32_t i = 0; i < p->count && coplanar; i++)
        coplanar = fabs(geo_plane_distance(plane, v[i].position)) <= b->epsilon;
    if (coplanar)
        return 0;
    const double *n = p->plane.n, *m = plane->n;
    double c[3];
    geo_d3_cross(n, m, c);
    double sine = geo_d3_length(c);
    double eps = b->epsilon * (sine < 1 ? sine : 1);
    unsigned sides = 0;
    for (uint32_t i = 0; i < p->count; i++) {
        double s = geo_plane_distance(plane, v[i].position);
        if (s > eps)
            sides |= GEO_SIDE_FRONT;
        else if (s < -eps)
            sides |= GEO_SIDE_BACK;
    }
    /* all corners within the in-plane tolerance but not coplanar: a plane
     * through a corner or an edge; the polygon is on the side of its far corner */
    if (sides == 0) {
        double far = 0;
        for (uint32_t i = 0; i < p->count; i++) {
            double s = geo_plane_distance(plane, v[i].position);
            if (fabs(s) > fabs(far))
                far = s;
        }
        sides = far > 0 ? GEO_SIDE_FRONT : GEO_SIDE_BACK;
    }
    return sides;
}

typedef enum { PART_COPLANAR_FRONT, PART_COPLANAR_BACK, PART_FRONT, PART_BACK, PART_SPLIT } part_kind;

/* Classifies polygon id against plane; a straddler is split (§4.9) into
 * *front_id / *back_id (UINT32_MAX for a part that vanished). */
static part_kind partition_poly(geo_bsp *b, uint32_t id, const geo_plane *plane, uint32_t *front_id,
                                uint32_t *back_id, geo_poly_vertex *scratch, uint32_t scratch_half)
{
    unsigned sides = classify_poly(b, id, plane);
    *front_id = *back_id = UINT32_MAX;
    if (sides == 0) {
        const geo_plane *own = &b->polys[id].plane;
        double dot = geo_d3_dot(own->n, plane->n);
        return dot >= 0 ? PART_COPLANAR_FRONT : PART_COPLANAR_BACK;
    }
    if (sides == GEO_SIDE_FRONT)
        return PART_FRONT;
    if (sides == GEO_SIDE_BACK)
        return PART_BACK;
    bsp_poly p = b->polys[id];
    uint32_t nf, nb;
    geo_poly_vertex *front = scratch, *back = scratch + scratch_half;
    geo_polygon_split(b->verts + p.first, p.count, plane, b->epsilon, p.plane.n, front, &nf, back, &nb);
    b->splits++;
    if (nf >= 3)
        *front_id = bsp_add_poly(b, front, nf, p.source, &p.plane);
    if (nb >= 3)
        *back_id = bsp_add_poly(b, back, nb, p.source, &p.plane);
    return PART_SPLIT;
}

/* ---- building --------------------------------------------------------------- */

static uint64_t splitmix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

static uint32_t choose_splitter(geo_bsp *b, const id_list *list, uint64_t counter)
{
    const geo_bsp_options *o = &b->options;
    if (o->strategy == GEO_BSP_FIRST || list->n == 1)
        return 0;
    uint64_t h = splitmix64(o->seed ^ splitmix64(counter));
    if (o->strategy == GEO_BSP_RANDOM)
        return (uint32_t)(h % list->n);
    uint32_t candidates = list->n < o->candidates ? list->n : o->candidates;
    uint32_t sample = list->n < o->score_sample ? list->n : o->score_sample;
    double best = INFINITY;
    uint32_t best_index = 0;
    for (uint32_t c = 0; c < candidates; c++) {
        uint32_t index = candidates == list->n ? c : (uint32_t)(splitmix64(h + c) % list->n);
        const geo_plane *plane = &b->polys[list->v[index]].plane;
        uint32_t front = 0, back = 0, spans = 0;
        for (uint32_t s = 0; s < sample; s++) {
            uint32_t k = sample == list->n ? s : (uint32_t)(((uint64_t)s * list->n) / sample);
            unsigned sides = classify_poly(b, list->v[k], plane);
            if (sides == GEO_SIDE_FRONT)
                front++;
            else if (sides == GEO_SIDE_BACK)
                back++;
            else if (sides)
                spans++;
        }
        double score = spans * (double)o->split_weight + fabs((double)front - (double)back);
        if (score < best) {
            best = score;
            best_index = index;
        }
    }
    return best_index;
}

typedef struct build_item {
    int32_t node;   /* existing node to insert into, or -1: make one */
    int32_t parent; /* for a new node: the parent (-1: root) */
    bool front;     /* ... and which side */
    uint32_t depth;
    id_list list;
} build_item;

typedef struct build_stack {
    build_item *v;
    size_t n, cap;
} build_stack;

static bool stack_push(geo_bsp *b, build_stack *s, build_item item)
{
    if (!bsp_grow(b, (void **)&s->v, &s->cap, s->n + 1, sizeof *s->v))
        return false;
    s->v[s->n++] = item;
    return true;
}

static int32_t new_node(geo_bsp *b, const geo_plane *plane, uint32_t depth)
{
    if (!bsp_grow(b, (void **)&b->nodes, &b->node_capacity, b->node_count + 1, sizeof(bsp_node)))
        return -1;
    bsp_node *n = &b->nodes[b->node_count];
    memset(n, 0, sizeof *n);
    n->plane = *plane;
    n->front = n->back = -1;
    n->depth = depth;
    return (int32_t)b->node_count++;
}

/* Inserts the polygons of `list` (consumed) into the tree rooted at *root
 * (-1: empty), BuildBSP of §12.5.1 without recursion. */
static bool bsp_insert(geo_bsp *b, int32_t *root, id_list list)
{
    build_stack stack = {0};
    uint32_t max_corners = 3;
    for (size_t i = 0; i < b->poly_count; i++)
        if (b->polys[i].count > max_corners)
            max_corners = b->polys[i].count;
    geo_poly_vertex *scratch = geo_alloc(b->allocator, (size_t)4 * max_corners * sizeof *scratch);
    if (!scratch) {
        list_free(b, &list);
        b->fail_status = geo_fail_oom();
        b->failed = true;
        return false;
    }
    build_item first = {*root, -1, false, 1, list};
    if (!stack_push(b, &stack, first))
        list_free(b, &list);
    uint64_t counter = b->node_count;
    while (stack.n > 0 && !b->failed) {
        build_item it = stack.v[--stack.n];
        if (it.list.n == 0) {
            list_free(b, &it.list);
            continue;
        }
        int32_t node = it.node;
        uint32_t depth = it.depth;
        if (node < 0) {
            if (depth > b->options.max_depth) {
                b->fail_status = geo_fail(GEO_ERR_LIMIT, "BSP: depth would exceed %u", b->options.max_depth);
                b->failed = true;
                list_free(b, &it.list);
                break;
            }
            uint32_t s = choose_splitter(b, &it.list, counter++);
            geo_plane plane = b->polys[it.list.v[s]].plane;
            node = new_node(b, &plane, depth);
            if (node < 0) {
                list_free(b, &it.list);
                break;
            }
            if (it.parent < 0)
                *root = node;
            else if (it.front)
                b->nodes[it.parent].front = node;
            else
                b->nodes[it.parent].back = node;
        } else {
            depth = b->nodes[node].depth;
        }
        id_list front = {0}, back = {0};
        geo_plane plane = b->nodes[node].plane;
        for (uint32_t i = 0; i < it.list.n && !b->failed; i++) {
            uint32_t id = it.list.v[i], fid, bid;
            uint32_t corners = b->polys[id].count;
            if (corners > max_corners) {
                geo_poly_vertex *s2 = geo_realloc(b->allocator, scratch, (size_t)4 * max_corners * sizeof *s2,
                                                  (size_t)4 * corners * sizeof *s2);
                if (!s2) {
                    b->fail_status = geo_fail_oom();
                    b->failed = true;
                    break;
                }
                scratch = s2;
                max_corners = corners;
            }
            switch (partition_poly(b, id, &plane, &fid, &bid, scratch, 2 * max_corners)) {
            case PART_COPLANAR_FRONT:
            case PART_COPLANAR_BACK: node_add_poly(b, &b->nodes[node], id); break;
            case PART_FRONT: list_push(b, &front, id); break;
            case PART_BACK: list_push(b, &back, id); break;
            case PART_SPLIT:
                if (fid != UINT32_MAX)
                    list_push(b, &front, fid);
                if (bid != UINT32_MAX)
                    list_push(b, &back, bid);
                break;
            }
        }
        list_free(b, &it.list);
        const bsp_node *n = &b->nodes[node];
        build_item fi = {n->front, node, true, depth + 1, front};
        build_item bi = {n->back, node, false, depth + 1, back};
        if (b->failed || !stack_push(b, &stack, bi)) {
            list_free(b, &front);
            list_free(b, &back);
            break;
        }
        if (!stack_push(b, &stack, fi)) {
            list_free(b, &front);
            break;
        }
    }
    while (stack.n > 0)
        list_free(b, &stack.v[--stack.n].list);
    bsp_charge(b, -(int64_t)(stack.cap * sizeof *stack.v));
    geo_free(b->allocator, stack.v, stack.cap * sizeof *stack.v);
    geo_free(b->allocator, scratch, (size_t)4 * max_corners * sizeof *scratch);
    return !b->failed;
}

static geo_bsp *bsp_create(const geo_allocator *allocator, const geo_bsp_options *options, double diagonal)
{
    geo_bsp *b = geo_alloc(allocator, sizeof *b);
    if (!b)
        return NULL;
    memset(b, 0, sizeof *b);
    b->allocator = allocator;
    b->options = options ? *options : geo_bsp_options_default();
    if (!b->options.candidates)
        b->options.candidates = GEO_BSP_DEFAULT_CANDIDATES;
    if (!(b->options.split_weight > 0))
        b->options.split_weight = GEO_BSP_DEFAULT_SPLIT_WEIGHT;
    if (!b->options.score_sample)
        b->options.score_sample = GEO_BSP_DEFAULT_SCORE_SAMPLE;
    if (!b->options.memory_limit)
        b->options.memory_limit = GEO_BSP_DEFAULT_MEMORY_LIMIT;
    if (!b->options.max_depth)
        b->options.max_depth = GEO_BSP_DEFAULT_MAX_DEPTH;
    b->limit = b->options.memory_limit;
    b->epsilon = b->options.epsilon > 0 ? b->options.epsilon : geo_plane_tolerance(diagonal);
    b->root = -1;
    return b;
}

static bool is_planar(const geo_poly_vertex *v, uint32_t n, double eps)
{
    double nn[3], c[3] = {0, 0, 0};
    newell(v, n, nn);
    double len = geo_d3_length(nn);
    if (!(len > 0))
        return true; /* degenerate: dropped later */
    for (uint32_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            c[k] += v[i].position[k] / n;
    for (uint32_t i = 0; i < n; i++) {
        double d = 0;
        for (int k = 0; k < 3; k++)
            d += (v[i].position[k] - c[k]) * nn[k] / len;
        if (fabs(d) > eps)
            return false;
    }
    return true;
}

/* Ear-clips a polygon (projected on its dominant plane) into triangles. */
static geo_status add_triangulated(geo_bsp *b, const geo_poly_vertex *v, uint32_t n, uint32_t source, id_list *ids,
                                   uint32_t *degenerate)
{
    double nn[3];
    newell(v, n, nn);
    int axis = 0;
    for (int k = 1; k < 3; k++)
        if (fabs(nn[k]) > fabs(nn[axis]))
            axis = k;
    int u = (axis + 1) % 3, w = (axis + 2) % 3;
    double *xy = geo_alloc(b->allocator, (size_t)n * 2 * sizeof *xy);
    if (!xy)
        return geo_fail_oom();
    for (uint32_t i = 0; i < n; i++) {
        xy[2 * i] = v[i].position[u];
        xy[2 * i + 1] = v[i].position[w];
    }
    uint32_t offsets[2] = {0, n};
    geo_polygon2d poly = {xy, offsets, 1};
    geo_triangulation t;
    geo_triangulate_options to = {.method = GEO_TRIANGULATE_EAR, .allocator = b->allocator};
    geo_status s = geo_polygon2d_triangulate(&poly, &to, &t, NULL);
    geo_free(b->allocator, xy, (size_t)n * 2 * sizeof *xy);
    if (s)
        return s;
    bool dropped = false;
    for (uint32_t k = 0; k < t.triangle_count && !b->failed; k++) {
        /* A projection that crosses itself gets points at the crossings
         * (CDT): they have no corner of the face to take attributes from,
         * so their triangles are left out as degenerate. */
        const uint32_t *c3 = t.triangles + 3 * (size_t)k;
        if (c3[0] >= n || c3[1] >= n || c3[2] >= n) {
            dropped = true;
            continue;
        }
        geo_poly_vertex tri[3];
        for (int c = 0; c < 3; c++)
            tri[c] = v[c3[c]];
        /* keep the face's winding: the projection may have mirrored it */
        if (nn[axis] < 0) {
            geo_poly_vertex tmp = tri[1];
            tri[1] = tri[2];
            tri[2] = tmp;
        }
        uint32_t id = bsp_add_poly(b, tri, 3, source, NULL);
        if (id == UINT32_MAX) {
            dropped |= !b->failed;
            continue;
        }
        list_push(b, ids, id);
    }
    geo_triangulation_free(&t);
    *degenerate += dropped; /* a face counts once, whatever of it was lost */
    return b->failed ? b->fail_status : GEO_OK;
}

/* The mesh's faces as polygons, attributes included; returns their ids.
 * Non-planar faces are triangulated first and counted. */
static geo_status add_mesh_polys(geo_bsp *b, const geo_mesh *mesh, id_list *ids, uint32_t *degenerate,
                                 uint32_t *nonplanar)
{
    geo_status s = geo_mesh_check(mesh);
    if (s)
        return s;
    uint32_t max_corners = 3;
    for (uint32_t f = 0; f < mesh->face_count; f++)
        if (geo_mesh_face_size(mesh, f) > max_corners)
            max_corners = geo_mesh_face_size(mesh, f);
    geo_poly_vertex *v = geo_alloc(b->allocator, (size_t)max_corners * sizeof *v);
    if (!v)
        return geo_fail_oom();
    memset(v, 0, (size_t)max_corners * sizeof *v);
    *degenerate = 0;
    *nonplanar = 0;
    for (uint32_t f = 0; f < mesh->face_count && !b->failed; f++) {
        const uint32_t *c = geo_mesh_face(mesh, f);
        uint32_t n = geo_mesh_face_size(mesh, f);
        for (uint32_t i = 0; i < n; i++) {
            uint32_t k = c[i];
            memset(&v[i], 0, sizeof v[i]);
            for (int j = 0; j < 3; j++)
                v[i].position[j] = mesh->positions[3 * (size_t)k + j];
            if (mesh->normals)
                memcpy(v[i].normal, mesh->normals + 3 * (size_t)k, 3 * sizeof(float));
            if (mesh->uvs)
                memcpy(v[i].uv, mesh->uvs + 2 * (size_t)k, 2 * sizeof(float));
            if (mesh->colors)
                memcpy(v[i].color, mesh->colors + 4 * (size_t)k, 4 * sizeof(float));
        }
        if (n > 3 && !is_planar(v, n, b->epsilon)) {
            /* a split assumes a planar polygon: triangulate this one first */
            s = add_triangulated(b, v, n, f, ids, degenerate);
            if (s)
                break;
            (*nonplanar)++;
            continue;
        }
        uint32_t id = bsp_add_poly(b, v, n, f, NULL);
        if (id == UINT32_MAX) {
            if (b->failed)
                break;
            (*degenerate)++;
            continue;
        }
        list_push(b, ids, id);
    }
    geo_free(b->allocator, v, (size_t)max_corners * sizeof *v);
    if (s)
        return s;
    return b->failed ? b->fail_status : GEO_OK;
}

static const char *const strategy_names[] = {[GEO_BSP_BALANCED] = "balanced", [GEO_BSP_FIRST] = "first",
                                             [GEO_BSP_RANDOM] = "random"};

const char *geo_bsp_strategy_name(geo_bsp_strategy strategy)
{
    return geo_enum_name(strategy_names, GEO_COUNT_OF(strategy_names), (int)strategy);
}

geo_status geo_bsp_strategy_from_name(const char *name, geo_bsp_strategy *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(strategy_names, GEO_COUNT_OF(strategy_names), "strategy", name, &value);
    if (!s)
        *out = (geo_bsp_strategy)value;
    return s;
}

geo_bsp_options geo_bsp_options_default(void)
{
    geo_bsp_options o;
    memset(&o, 0, sizeof o);
    o.candidates = GEO_BSP_DEFAULT_CANDIDATES;
    o.split_weight = GEO_BSP_DEFAULT_SPLIT_WEIGHT;
    o.score_sample = GEO_BSP_DEFAULT_SCORE_SAMPLE;
    o.memory_limit = GEO_BSP_DEFAULT_MEMORY_LIMIT;
    o.max_depth = GEO_BSP_DEFAULT_MAX_DEPTH;
    return o;
}

void geo_bsp_destroy(geo_bsp *b)
{
    if (!b)
        return;
    const geo_allocator *a = b->allocator;
    for (size_t i = 0; i < b->node_count; i++)
        geo_free(a, b->nodes[i].polys, (size_t)b->nodes[i].capacity * 4);
    geo_free(a, b->nodes, b->node_capacity * sizeof *b->nodes);
    geo_free(a, b->polys, b->poly_capacity * sizeof *b->polys);
    geo_free(a, b->verts, b->vert_capacity * sizeof *b->verts);
    geo_free(a, b->fragments, (size_t)b->fragment_count * sizeof *b->fragments);
    geo_free(a, b, sizeof *b);
}

/* Lists the polygons stored in the tree (in node order) as its fragments. */
static geo_status collect_fragments(geo_bsp *b)
{
    uint64_t total = 0;
    for (size_t i = 0; i < b->node_count; i++)
        total += b->nodes[i].count;
    geo_free(b->allocator, b->fragments, (size_t)b->fragment_count * sizeof *b->fragments);
    b->fragment_count = 0;
    b->fragments = geo_alloc(b->allocator, (size_t)total * sizeof(uint32_t));
    if (!b->fragments)
        return geo_fail_oom();
    uint32_t k = 0;
    for (size_t i = 0; i < b->node_count; i++)
        for (uint32_t j = 0; j < b->nodes[i].count; j++)
            b->fragments[k++] = b->nodes[i].polys[j];
    b->fragment_count = k;
    return GEO_OK;
}

/* The largest coordinate's magnitude: what the rounding of planes and
 * split points scales with. */
static double mesh_reach(const geo_mesh *m)
{
    geo_bounds bb;
    geo_mesh_bounds(m, &bb);
    double r = 0;
    for (int k = 0; k < 3; k++) {
        r = fmax(r, fabs((double)bb.min[k]));
        r = fmax(r, fabs((double)bb.max[k]));
    }
    return r;
}

/* The thinnest plane the double arithmetic can honour: the rounding of
 * coordinates of magnitude r carried through chains of splits stays below
 * BSP_ROUNDING_FLOOR * r (some 4500 double ulps). A thinner tolerance
 * splits every polygon on rounding noise until the memory limit. */
#define BSP_ROUNDING_FLOOR 1e-12

geo_status geo_bsp_build(const geo_mesh *mesh, const geo_bsp_options *options, geo_bsp **out,
                         geo_bsp_stats *stats)
{
    *out = NULL;
    double t0 = geo_cpu_seconds();
    geo_bsp *b = bsp_create(mesh->allocator, options, geo_mesh_diagonal(mesh));
    if (!b)
        return geo_fail_oom();
    b->epsilon = fmax(b->epsilon, BSP_ROUNDING_FLOOR * mesh_reach(mesh));
    id_list ids = {0};
    uint32_t degenerate = 0, nonplanar = 0;
    geo_status s = add_mesh_polys(b, mesh, &ids, &degenerate, &nonplanar);
    if (s) {
        geo_free(b->allocator, ids.v, (size_t)ids.cap * 4);
        geo_bsp_destroy(b);
        return s;
    }
    uint32_t input = ids.n;
    b->splits = 0;
    if (!bsp_insert(b, &b->root, ids)) {
        s = b->fail_status;
        geo_bsp_destroy(b);
        return s;
    }
    s = collect_fragments(b);
    if (s) {
        geo_bsp_destroy(b);
        return s;
    }
    if (stats) {
        memset(stats, 0, sizeof *stats);
        stats->input_polygons = input;
        stats->degenerate = degenerate;
        stats->nonplanar = nonplanar;
        stats->nodes = (uint32_t)b->node_count;
        stats->fragments = b->fragment_count;
        stats->splits = b->splits;
        stats->growth = input ? (double)b->fragment_count / input : 0;
        uint64_t leaves = 0, leaf_depth = 0;
        for (size_t i = 0; i < b->node_count; i++) {
            const bsp_node *n = &b->nodes[i];
            if (n->depth > stats->max_depth)
                stats->max_depth = n->depth;
            if (n->front < 0 && n->back < 0) {
                leaves++;
                leaf_depth += n->depth;
            }
        }
        stats->mean_leaf_depth = leaves ? (double)leaf_depth / leaves : 0;
        stats->memory_bytes = b->peak;
        stats->seconds = geo_cpu_seconds() - t0;
    }
    *out = b;
    return GEO_OK;
}

uint32_t geo_bsp_fragment_count(const geo_bsp *b)
{
    return b->fragment_count;
}

const geo_poly_vertex *geo_bsp_fragment(const geo_bsp *b, uint32_t fragment, uint32_t *corner_count,
                                        uint32_t *source_face)
{
    if (fragment >= b->fragment_count)
        return NULL;
    const bsp_poly *p = &b->polys[b->fragments[fragment]];
    if (corner_count)
        *corner_count = p->count;
    if (source_face)
        *source_face = p->source;
    return b->verts + p->first;
}

/* ---- traversal ------------------------------------------------------------ */

typedef struct walk_item {
    int32_t node;
    bool emit; /* emit the node's own polygons (else: visit the subtree) */
} walk_item;

geo_status geo_bsp_order(const geo_bsp *b, const double eye[3], bool front_to_back, const double (*frustum)[3],
                         uint32_t *order, uint32_t *count)
{
    *count = 0;
    if (b->root < 0)
        return GEO_OK;
    /* fragment index of each pool polygon, to report fragment numbers */
    const size_t index_bytes = b->poly_count * sizeof(uint32_t), stack_bytes = (2 * b->node_count + 2) * sizeof(walk_item);
    uint32_t *index_of = geo_alloc(b->allocator, index_bytes);
    walk_item *stack = geo_alloc(b->allocator, stack_bytes);
    if (!index_of || !stack) {
        geo_free(b->allocator, index_of, index_bytes);
        geo_free(b->allocator, stack, stack_bytes);
        return geo_fail_oom();
    }
    for (uint32_t f = 0; f < b->fragment_count; f++)
        index_of[b->fragments[f]] = f;
    size_t top = 0;
    stack[top++] = (walk_item){b->root, false};
    uint32_t k = 0;
    while (top > 0) {
        walk_item it = stack[--top];
        const bsp_node *n = &b->nodes[it.node];
        if (it.emit) {
            for (uint32_t i = 0; i < n->count; i++)
                order[k++] = index_of[n->polys[i]];
            continue;
        }
        if (frustum) {
            int front = 0, back = 0;
            for (int c = 0; c < 8; c++) {
                double s = geo_plane_distance(&n->plane, frustum[c]);
                front += s > b->epsilon;
                back += s < -b->epsilon;
            }
            if (front == 8) { /* the frustum is wholly in front: nothing behind, nor in the plane, is seen */
                if (n->front >= 0)
                    stack[top++] = (walk_item){n->front, false};
                continue;
            }
            if (back == 8) {
                if (n->back >= 0)
                    stack[top++] = (walk_item){n->back, false};
                continue;
            }
        }
        /* §12.5.2: if n · prp > -D (the eye is in front) draw back, node, front */
        bool eye_front = geo_plane_distance(&n->plane, eye) > 0;
        int32_t far = eye_front ? n->back : n->front, near = eye_front ? n->front : n->back;
        /* pushed in reverse: far is popped first */
        if (near >= 0)
            stack[top++] = (walk_item){near, false};
        stack[top++] = (walk_item){it.node, true};
        if (far >= 0)
            stack[top++] = (walk_item){far, false};
    }
    if (front_to_back)
        for (uint32_t i = 0, j = k ? k - 1 : 0; i < j; i++, j--) {
            uint32_t t = order[i];
            order[i] = order[j];
            order[j] = t;
        }
    *count = k;
    geo_free(b->allocator, index_of, index_bytes);
    geo_free(b->allocator, stack, stack_bytes);
    return GEO_OK;
}

static geo_status polys_to_mesh(const geo_bsp *b, const uint32_t *ids, uint32_t count, geo_mesh **out)
{
    geo_mesh *m;
    geo_status s = geo_mesh_create(b->allocator, &m);
    if (s)
        return s;
    uint64_t corners = 0;
    for (uint32_t i = 0; i < count; i++)
        corners += b->polys[ids[i]].count;
    if (corners > UINT32_MAX) {
        geo_mesh_destroy(m);
        return geo_fail(GEO_ERR_LIMIT, "BSP: too many fragment corners for one mesh");
    }
    s = geo_mesh_reserve(m, (uint32_t)corners, count, (uint32_t)corners);
    if (!s)
        s = geo_mesh_enable_attributes(m, GEO_ATTR_NORMAL | GEO_ATTR_UV | GEO_ATTR_COLOR);
    uint32_t *face = NULL;
    uint32_t face_cap = 0;
    for (uint32_t i = 0; i < count && !s; i++) {
        const bsp_poly *p = &b->polys[ids[i]];
        uint32_t first;
        s = geo_mesh_add_vertices(m, p->count, &first);
        if (s)
            break;
        if (p->count > face_cap) {
            uint32_t *f2 = geo_realloc(b->allocator, face, face_cap * sizeof *f2, p->count * sizeof *f2);
            if (!f2) {
                s = geo_fail_oom();
                break;
            }
            face = f2;
            face_cap = p->count;
        }
        for (uint32_t c = 0; c < p->count; c++) {
            const geo_poly_vertex *v = b->verts + p->first + c;
            uint32_t k = first + c;
            for (int j = 0; j < 3; j++) {
                m->positions[3 * (size_t)k + j] = (float)v->position[j];
                m->normals[3 * (size_t)k + j] = v->normal[j];
            }
            memcpy(m->uvs + 2 * (size_t)k, v->uv, sizeof v->uv);
            memcpy(m->colors + 4 * (size_t)k, v->color, sizeof v->color);
            face[c] = k;
        }
        s = geo_mesh_add_face(m, face, p->count);
    }
    geo_free(b->allocator, face, face_cap * sizeof *face);
    if (s) {
        geo_mesh_destroy(m);
        return s;
    }
    *out = m;
    return GEO_OK;
}

geo_status geo_bsp_fragments_mesh(const geo_bsp *b, const uint32_t *order, uint32_t count, geo_mesh **out)
{
    *out = NULL;
    const size_t ids_bytes = ((size_t)(order ? count : b->fragment_count) + 1) * sizeof(uint32_t);
    uint32_t *ids = geo_alloc(b->allocator, ids_bytes);
    if (!ids)
        return geo_fail_oom();
    uint32_t n = 0;
    if (order) {
        for (uint32_t i = 0; i < count; i++) {
            if (order[i] >= b->fragment_count) {
                geo_free(b->allocator, ids, ids_bytes);
                return geo_fail(GEO_ERR_INVALID_ARGUMENT, "BSP: fragment %u out of range (%u fragments)", order[i],
                                b->fragment_count);
            }
            ids[n++] = b->fragments[order[i]];
        }
    } else {
        memcpy(ids, b->fragments, b->fragment_count * sizeof *ids);
        n = b->fragment_count;
    }
    geo_status s = polys_to_mesh(b, ids, n, out);
    geo_free(b->allocator, ids, ids_bytes);
    return s;
}

geo_side geo_bsp_classify_point(const geo_bsp *b, const double p[3])
{
    if (b->root < 0)
        return GEO_SIDE_FRONT;
    /* Points in a node's plane descend both ways; they are on the surface
     * when the two ways disagree. */
    const size_t stack_bytes = (b->node_count + 1) * sizeof(int32_t);
    int32_t *stack = geo_alloc(b->allocator, stack_bytes);
    if (!stack)
        return GEO_SIDE_ON;
    size_t top = 0;
    stack[top++] = b->root;
    unsigned seen = 0;
    size_t visits = 0;
    while (top > 0 && visits++ < b->node_count + 1) {
        const bsp_node *n = &b->nodes[stack[--top]];
        double s = geo_plane_distance(&n->plane, p);
        if (s >= -b->epsilon) {
            if (n->front >= 0)
                stack[top++] = n->front;
            else
                seen |= GEO_SIDE_FRONT;
        }
        if (s <= b->epsilon) {
            if (n->back >= 0)
                stack[top++] = n->back;
            else
                seen |= GEO_SIDE_BACK;
        }
    }
    geo_free(b->allocator, stack, stack_bytes);
    return seen == GEO_SIDE_FRONT ? GEO_SIDE_FRONT : seen == GEO_SIDE_BACK ? GEO_SIDE_BACK : GEO_SIDE_ON;
}

/* ---- CSG on solid BSP trees ------------------------------------------------ */

/* csg.js's operations (Evan Wallace, MIT), on trees sharing one pool:
 * clip removes the parts of polygons inside the other solid, invert turns a
 * solid inside out. */

static void bsp_flip_poly(geo_bsp *b, uint32_t id)
{
    bsp_poly *p = &b->polys[id];
    geo_poly_vertex *v = b->verts + p->first;
    for (uint32_t i = 0, j = p->count - 1; i < j; i++, j--) {
        geo_poly_vertex t = v[i];
        v[i] = v[j];
        v[j] = t;
    }
    for (uint32_t i = 0; i < p->count; i++)
        for (int k = 0; k < 3; k++)
            v[i].normal[k] = -v[i].normal[k];
    for (int k = 0; k < 3; k++)
        p->plane.n[k] = -p->plane.n[k];
    p->plane.d = -p->plane.d;
}

/* Node indices of the tree, parents first; on failure *out is freed. */
static bool tree_nodes(geo_bsp *b, int32_t root, id_list *out)
{
    out->n = 0;
    if (root < 0)
        return true;
    bool ok = list_push(b, out, (uint32_t)root);
    for (uint32_t i = 0; ok && i < out->n; i++) {
        const bsp_node *n = &b->nodes[out->v[i]];
        if (n->front >= 0)
            ok = list_push(b, out, (uint32_t)n->front);
        if (ok && n->back >= 0)
            ok = list_push(b, out, (uint32_t)n->back);
    }
    if (!ok)
        list_free(b, out);
    return ok;
}

static bool csg_invert(geo_bsp *b, int32_t root)
{
    id_list nodes = {0};
    if (!tree_nodes(b, root, &nodes))
        return false;
    for (uint32_t i = 0; i < nodes.n; i++) {
        bsp_node *n = &b->nodes[nodes.v[i]];
        for (uint32_t k = 0; k < n->count; k++)
            bsp_flip_poly(b, n->polys[k]);
        for (int k = 0; k < 3; k++)
            n->plane.n[k] = -n->plane.n[k];
        n->plane.d = -n->plane.d;
        int32_t t = n->front;
        n->front = n->back;
        n->back = t;
    }
    list_free(b, &nodes);
    return true;
}

typedef struct clip_item {
    int32_t node;
    id_list list;
} clip_item;

/* The parts of the polygons of `in` (consumed) outside the solid of the
 * tree rooted at root, into *out. Coplanar polygons follow their facing:
 * same facing as the node counts as in front. */
static bool csg_clip_polygons(geo_bsp *b, int32_t root, id_list in, id_list *out, geo_poly_vertex **scratch,
                              uint32_t *scratch_corners)
{
    if (root < 0) {
        for (uint32_t i = 0; i < in.n; i++)
            list_push(b, out, in.v[i]);
        list_free(b, &in);
        return !b->failed;
    }
    clip_item *stack = NULL;
    size_t top = 0, cap = 0;
    if (!bsp_grow(b, (void **)&stack, &cap, 1, sizeof *stack)) {
        list_free(b, &in);
        return false;
    }
    stack[top++] = (clip_item){root, in};
    while (top > 0 && !b->failed) {
        clip_item it = stack[--top];
        const bsp_node *n = &b->nodes[it.node];
        geo_plane plane = n->plane;
        int32_t fchild = n->front, bchild = n->back;
        id_list front = {0}, back = {0};
        for (uint32_t i = 0; i < it.list.n && !b->failed; i++) {
            uint32_t id = it.list.v[i], fid, bid;
            uint32_t corners = b->polys[id].count;
            if (corners > *scratch_corners) {
                geo_poly_vertex *s2 = geo_realloc(b->allocator, *scratch, (size_t)4 * *scratch_corners * sizeof *s2,
                                                  (size_t)4 * corners * sizeof *s2);
                if (!s2) {
                    b->fail_status = geo_fail_oom();
                    b->failed = true;
                    break;
                }
                *scratch = s2;
                *scratch_corners = corners;
            }
            switch (partition_poly(b, id, &plane, &fid, &bid, *scratch, 2 * *scratch_corners)) {
            case PART_COPLANAR_FRONT:
            case PART_FRONT: list_push(b, &front, id); break;
            case PART_COPLANAR_BACK:
            case PART_BACK: list_push(b, &back, id); break;
            case PART_SPLIT:
                if (fid != UINT32_MAX)
                    list_push(b, &front, fid);
                if (bid != UINT32_MAX)
                    list_push(b, &back, bid);
                break;
            }
        }
        list_free(b, &it.list);
        /* empty lists end here: walking on would visit the whole subtree */
        if (front.n == 0)
            list_free(b, &front);
        else if (fchild >= 0) {
            if (!bsp_grow(b, (void **)&stack, &cap, top + 1, sizeof *stack)) {
                list_free(b, &front);
                list_free(b, &back);
                break;
            }
            stack[top++] = (clip_item){fchild, front};
        } else {
            for (uint32_t i = 0; i < front.n; i++)
                list_push(b, out, front.v[i]);
            list_free(b, &front);
        }
        if (back.n > 0 && bchild >= 0) {
            if (!bsp_grow(b, (void **)&stack, &cap, top + 1, sizeof *stack)) {
                list_free(b, &back);
                break;
            }
            stack[top++] = (clip_item){bchild, back};
        } else {
            list_free(b, &back); /* inside the solid */
        }
    }
    while (top > 0)
        list_free(b, &stack[--top].list);
    bsp_charge(b, -(int64_t)(cap * sizeof *stack));
    geo_free(b->allocator, stack, cap * sizeof *stack);
    return !b->failed;
}

/* Clips every node's polygons of tree a by the solid of tree b. */
static bool csg_clip_to(geo_bsp *b, int32_t a, int32_t other)
{
    id_list nodes = {0};
    if (!tree_nodes(b, a, &nodes))
        return false;
    geo_poly_vertex *scratch = NULL;
    uint32_t scratch_corners = 0;
    for (uint32_t i = 0; i < nodes.n && !b->failed; i++) {
        bsp_node *n = &b->nodes[nodes.v[i]];
        id_list in = {n->polys, n->count, n->capacity}, out = {0};
        n->polys = NULL;
        n->count = n->capacity = 0;
        if (!csg_clip_polygons(b, other, in, &out, &scratch, &scratch_corners)) {
            list_free(b, &out);
            break;
        }
        n = &b->nodes[nodes.v[i]];
        n->polys = out.v;
        n->count = out.n;
        n->capacity = out.cap;
    }
    geo_free(b->allocator, scratch, (size_t)4 * scratch_corners * sizeof *scratch);
    list_free(b, &nodes);
    return !b->failed;
}

/* Every polygon of the tree into *out; on failure *out is freed. */
static bool csg_all_polygons(geo_bsp *b, int32_t root, id_list *out)
{
    id_list nodes = {0};
    if (!tree_nodes(b, root, &nodes)) {
        list_free(b, out);
        return false;
    }
    for (uint32_t i = 0; i < nodes.n && !b->failed; i++) {
        const bsp_node *n = &b->nodes[nodes.v[i]];
        for (uint32_t k = 0; k < n->count; k++)
            list_push(b, out, n->polys[k]);
    }
    list_free(b, &nodes);
    if (b->failed)
        list_free(b, out);
    return !b->failed;
}

static const char *const csg_op_names[] = {[GEO_CSG_UNION] = "union", [GEO_CSG_INTERSECTION] = "intersection",
                                           [GEO_CSG_DIFFERENCE] = "difference"};

const char *geo_csg_op_name(geo_csg_op op)
{
    return geo_enum_name(csg_op_names, GEO_COUNT_OF(csg_op_names), (int)op);
}

geo_status geo_csg_op_from_name(const char *name, geo_csg_op *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(csg_op_names, GEO_COUNT_OF(csg_op_names), "operation", name, &value);
    if (!s)
        *out = (geo_csg_op)value;
    return s;
}

static const char *const csg_backend_names[] = {[GEO_CSG_BSP] = "bsp", [GEO_CSG_CGAL] = "cgal"};

const char *geo_csg_backend_name(geo_csg_backend backend)
{
    return geo_enum_name(csg_backend_names, GEO_COUNT_OF(csg_backend_names), (int)backend);
}

geo_status geo_csg_backend_from_name(const char *name, geo_csg_backend *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(csg_backend_names, GEO_COUNT_OF(csg_backend_names), "backend", name, &value);
    if (!s)
        *out = (geo_csg_backend)value;
    return s;
}

/* A solid must be closed; inward-facing solids are flipped. */
static geo_status check_solid(const geo_mesh *m, const char *name, bool *inward)
{
    geo_status s = geo_mesh_check(m);
    if (s)
        return geo_fail(s, "%s: %s", name, geo_last_error());
    geo_mesh_report r;
    s = geo_mesh_validate(m, &r);
    if (s)
        return s;
    if (m->face_count == 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: mesh is empty", name);
    if (!r.closed)
        return geo_fail(GEO_ERR_INVALID_DATA,
                        "%s: mesh is not closed (%llu boundary edges, %llu non-manifold edges): CSG needs solids",
                        name, (unsigned long long)r.boundary_edges, (unsigned long long)r.nonmanifold_edges);
    if (!r.oriented)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: faces are not consistently oriented", name);
    *inward = geo_mesh_volume(m) < 0;
    return GEO_OK;
}

/* The plane thickness of a CSG's trees is relative to the smaller
 * operand's size, not the larger's: a tolerance taken from the larger one
 * swallows a small operand whole (a unit sphere minus a box of 1e-5 lost
 * half the sphere). It may not fall below the rounding of the larger
 * operand's coordinates carried through chains of splits
 * (BSP_ROUNDING_FLOOR of the largest coordinate),
 * and it may not rise above csg.js's 1e-5 of the smaller size
 * (CSG_MAX_RELATIVE): a pair whose floor is above that is refused rather
 * than cut by noise. */
#define CSG_MAX_RELATIVE GEO_PLANE_RELATIVE_EPSILON

/* Where faces of the two operands nearly coincide, or meet at a grazing
 * angle, a BSP tolerance can fall between the two readings of one
 * configuration and cut it inconsistently; the result then fails its check
 * (csg_check_result). Such near-coincidences are specific to a tolerance,
 * so a failed result is made again at the next one of these (times the
 * smaller operand's diagonal, clamped to the floor). First the thinnest
 * plane still above the rounding of float coordinates (2^-24, 6e-8 of the
 * operand): it sees the fewest near-coincidences. Where float noise in
 * faces meant to be planar or coplanar defeats it, csg.js's 1e-5 absorbs
 * the noise; two between them as the last tries. On CGAL's data and
 * shapes offset against them the first try serves 36 cases in 39, and
 * every case in the tests is served by one of the four. */
static const double csg_try_relative[] = {1e-7, 1e-5, 1e-6, 3e-6};

/* The weld and T-junction tolerance, in plane thicknesses: a corner the
 * tree put on a plane is within one thickness of it along each of the two
 * fragments that meet there, so two copies of one point can lie up to
 * about two thicknesses apart. */
#define CSG_REPAIR_THICKNESSES 4.0

/* The smaller operand's diagonal and the rounding floor; refuses a pair
 * whose floor is above CSG_MAX_RELATIVE of that size. */
static geo_status csg_scales(const geo_mesh *ma, const geo_mesh *mb, double *small, double *floor_eps)
{
    double da = geo_mesh_diagonal(ma), db = geo_mesh_diagonal(mb);
    double reach = fmax(mesh_reach(ma), mesh_reach(mb));
    *small = fmin(da, db);
    *floor_eps = reach * BSP_ROUNDING_FLOOR;
    if (!(*small > 0) || !(CSG_MAX_RELATIVE * *small >= *floor_eps))
        return geo_fail(GEO_ERR_LIMIT,
                        "csg (bsp): the operands differ too much in scale for double precision (sizes %.3g and %.3g, "
                        "coordinates up to %.3g): the tolerance the smaller one needs (%.3g) is below the rounding "
                        "of the larger (%.3g); use the cgal backend (--backend cgal), which is exact",
                        da, db, reach, CSG_MAX_RELATIVE * *small, *floor_eps);
    return GEO_OK;
}

/* The result's fragments as one polygon soup (corner positions in
 * doubles), welded and rid of T-junctions (internal/csg_repair.h). */
static geo_status csg_result_mesh(geo_bsp *b, const id_list *result, geo_mesh **out)
{
    uint64_t corners = 0;
    for (uint32_t i = 0; i < result->n; i++)
        corners += b->polys[result->v[i]].count;
    if (corners > UINT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "csg (bsp): too many fragment corners for one mesh");
    double *xyz = geo_alloc_array(b->allocator, 3 * corners, sizeof *xyz);
    uint32_t *offsets = geo_alloc_array(b->allocator, (uint64_t)result->n + 1, sizeof *offsets);
    geo_status s = GEO_OK;
    if (!xyz || !offsets) {
        s = geo_fail_oom();
    } else {
        uint32_t k = 0;
        for (uint32_t i = 0; i < result->n; i++) {
            const bsp_poly *p = &b->polys[result->v[i]];
            offsets[i] = k;
            for (uint32_t c = 0; c < p->count; c++, k++)
                memcpy(xyz + 3 * (size_t)k, b->verts[p->first + c].position, 3 * sizeof *xyz);
        }
        offsets[result->n] = k;
        s = geo_csg_repair(b->allocator, xyz, offsets, result->n, CSG_REPAIR_THICKNESSES * b->epsilon, out, NULL);
    }
    geo_free_array(b->allocator, xyz, 3 * corners, sizeof *xyz);
    geo_free_array(b->allocator, offsets, (uint64_t)result->n + 1, sizeof *offsets);
    return s;
}

/* Never a silently wrong solid: the repaired result must be closed and
 * consistently oriented, and its volume within what the operation allows
 * (union between the larger operand and the sum, intersection between 0
 * and the smaller, difference between va - vb and va). CSG_VOLUME_SLACK of
 * the larger volume allows for the rounding to floats; the check catches
 * lost or inverted parts, not small errors. */
#define CSG_VOLUME_SLACK 1e-5

static geo_status csg_check_result(geo_csg_op op, const geo_mesh *ma, const geo_mesh *mb, const geo_mesh *m)
{
    geo_mesh_report r;
    geo_status s = geo_mesh_validate(m, &r);
    if (s)
        return s;
    if (!r.closed || !r.oriented)
        return geo_fail(GEO_ERR_INVALID_DATA,
                        "csg (bsp): the result is not a closed, oriented solid (%llu boundary edges, %llu non-manifold "
                        "edges%s): faces too close to coincide or to be told apart at the BSP's tolerance; use the "
                        "cgal backend (--backend cgal)",
                        (unsigned long long)r.boundary_edges, (unsigned long long)r.nonmanifold_edges,
                        r.oriented ? "" : ", inconsistent orientation");
    double va = fabs(geo_mesh_volume(ma)), vb = fabs(geo_mesh_volume(mb)), v = geo_mesh_volume(m);
    double lo = op == GEO_CSG_UNION ? fmax(va, vb) : op == GEO_CSG_INTERSECTION ? 0 : va - vb;
    double hi = op == GEO_CSG_UNION ? va + vb : op == GEO_CSG_INTERSECTION ? fmin(va, vb) : va;
    double slack = CSG_VOLUME_SLACK * fmax(va, vb);
    if (!(v >= lo - slack && v <= hi + slack))
        return geo_fail(GEO_ERR_INVALID_DATA,
                        "csg (bsp): the result's volume %.9g is outside what a %s of volumes %.9g and %.9g can give "
                        "([%.9g, %.9g]): the BSP's tolerance misjudged the operands; use the cgal backend "
                        "(--backend cgal)",
                        v, geo_csg_op_name(op), va, vb, lo, hi);
    return GEO_OK;
}

/* One run of csg.js's clip-and-invert at one tolerance, and the repair. */
static geo_status csg_bsp_run(geo_csg_op op, const geo_mesh *ma, const geo_mesh *mb, const geo_bsp_options *tree,
                              geo_mesh **out)
{
    geo_bsp *b = bsp_create(ma->allocator, tree, 0);
    if (!b)
        return geo_fail_oom();
    id_list la = {0}, lb = {0}, result = {0};
    uint32_t degenerate, nonplanar;
    int32_t a = -1, t = -1;
    geo_status s = add_mesh_polys(b, ma, &la, &degenerate, &nonplanar);
    if (!s)
        s = add_mesh_polys(b, mb, &lb, &degenerate, &nonplanar);
    if (s) {
        geo_free(b->allocator, la.v, (size_t)la.cap * 4);
        geo_free(b->allocator, lb.v, (size_t)lb.cap * 4);
        geo_bsp_destroy(b);
        return s;
    }
    bool ia = false, ib = false;
    s = check_solid(ma, "A", &ia);
    if (!s)
        s = check_solid(mb, "B", &ib);
    if (s) {
        geo_free(b->allocator, la.v, (size_t)la.cap * 4);
        geo_free(b->allocator, lb.v, (size_t)lb.cap * 4);
        geo_bsp_destroy(b);
        return s;
    }
    if (ia)
        for (uint32_t i = 0; i < la.n; i++)
            bsp_flip_poly(b, la.v[i]);
    if (ib)
        for (uint32_t i = 0; i < lb.n; i++)
            bsp_flip_poly(b, lb.v[i]);
    bool ok = bsp_insert(b, &a, la);
    if (ok)
        ok = bsp_insert(b, &t, lb);
    else
        list_free(b, &lb); /* bsp_insert consumes its list, but B's was never handed over */
    if (ok) {
        switch (op) {
        case GEO_CSG_UNION:
            ok = csg_clip_to(b, a, t) && csg_clip_to(b, t, a) && csg_invert(b, t) && csg_clip_to(b, t, a) &&
                 csg_invert(b, t) && csg_all_polygons(b, t, &result) && bsp_insert(b, &a, result);
            result = (id_list){0};
            break;
        case GEO_CSG_DIFFERENCE:
            ok = csg_invert(b, a) && csg_clip_to(b, a, t) && csg_clip_to(b, t, a) && csg_invert(b, t) &&
                 csg_clip_to(b, t, a) && csg_invert(b, t) && csg_all_polygons(b, t, &result) &&
                 bsp_insert(b, &a, result) && csg_invert(b, a);
            result = (id_list){0};
            break;
        case GEO_CSG_INTERSECTION:
            ok = csg_invert(b, a) && csg_clip_to(b, t, a) && csg_invert(b, t) && csg_clip_to(b, a, t) &&
                 csg_clip_to(b, t, a) && csg_all_polygons(b, t, &result) && bsp_insert(b, &a, result) &&
                 csg_invert(b, a);
            result = (id_list){0};
            break;
        }
    }
    if (ok)
        ok = csg_all_polygons(b, a, &result);
    if (!ok) {
        s = b->fail_status ? b->fail_status : geo_fail_oom();
        list_free(b, &result);
        geo_bsp_destroy(b);
        return s;
    }
    /* §8.6: every edge of the result lies on an edge of an operand or where
     * two faces cross; the fragments meet there only up to T-junctions and
     * rounding, which the repair closes */
    geo_mesh *m = NULL;
    s = csg_result_mesh(b, &result, &m);
    list_free(b, &result);
    geo_bsp_destroy(b);
    if (!s)
        s = csg_check_result(op, ma, mb, m);
    if (s) {
        geo_mesh_destroy(m);
        return s;
    }
    *out = m;
    return GEO_OK;
}

static geo_status csg_bsp(geo_csg_op op, const geo_mesh *ma, const geo_mesh *mb, const geo_bsp_options *options,
                          geo_mesh **out)
{
    geo_bsp_options tree = options ? *options : geo_bsp_options_default();
    if (tree.epsilon > 0) /* the caller's tolerance: no second try */
        return csg_bsp_run(op, ma, mb, &tree, out);
    double small, floor_eps;
    geo_status s = csg_scales(ma, mb, &small, &floor_eps);
    if (s)
        return s;
    double tried[GEO_COUNT_OF(csg_try_relative)];
    size_t n = 0;
    for (size_t k = 0; k < GEO_COUNT_OF(csg_try_relative); k++) {
        double eps = fmax(csg_try_relative[k] * small, floor_eps);
        bool seen = false;
        for (size_t j = 0; j < n; j++)
            seen = seen || tried[j] == eps;
        if (seen) /* clamped to the floor like an earlier one */
            continue;
        tried[n++] = eps;
        tree.epsilon = eps;
        s = csg_bsp_run(op, ma, mb, &tree, out);
        if (s != GEO_ERR_INVALID_DATA)
            break;
    }
    return s;
}

#ifdef GEO_HAVE_CGAL
/* A triangle copy, turned outward: corefinement reads an inward-facing
 * mesh as the space around it, where the BSP backend flips it. */
static geo_status triangulated_copy(const geo_mesh *m, geo_mesh **out)
{
    geo_status s = geo_mesh_copy(m, out);
    if (s)
        return s;
    if (geo_mesh_volume(*out) < 0)
        geo_mesh_flip(*out);
    if (!geo_mesh_is_triangles(*out)) {
        s = geo_mesh_triangulate(*out, NULL, NULL);
        if (s) {
            geo_mesh_destroy(*out);
            *out = NULL;
        }
    }
    return s;
}

#endif

static geo_status csg_cgal(geo_csg_op op, const geo_mesh *ma, const geo_mesh *mb, geo_mesh **out)
{
#ifdef GEO_HAVE_CGAL
    geo_mesh *ta = NULL, *tb = NULL;
    geo_status s = triangulated_copy(ma, &ta);
    if (!s)
        s = triangulated_copy(mb, &tb);
    double *pos = NULL;
    uint32_t *tris = NULL, nv = 0, nt = 0;
    if (!s)
        s = geo_cgal_boolean((int)op, ta->positions, ta->vertex_count, ta->indices, ta->face_count, tb->positions,
                             tb->vertex_count, tb->indices, tb->face_count, ma->allocator, &pos, &nv, &tris, &nt);
    geo_mesh_destroy(ta);
    geo_mesh_destroy(tb);
    if (s)
        return s;
    geo_mesh *m;
    s = geo_mesh_create(ma->allocator, &m);
    uint32_t first;
    if (!s && nv)
        s = geo_mesh_add_vertices(m, nv, &first);
    if (!s) {
        for (size_t i = 0; i < 3 * (size_t)nv; i++)
            m->positions[i] = (float)pos[i];
        s = geo_mesh_add_faces(m, tris, nt, 3);
    }
    geo_free(ma->allocator, pos, 3 * (size_t)nv * sizeof *pos);
    geo_free(ma->allocator, tris, 3 * (size_t)nt * sizeof *tris);
    if (s) {
        geo_mesh_destroy(m);
        return s;
    }
    *out = m;
    return GEO_OK;
#else
    (void)op;
    (void)ma;
    (void)mb;
    *out = NULL;
    return geo_fail(GEO_ERR_UNSUPPORTED, "the cgal CSG backend needs CGAL (built with GEO_WITH_CGAL=OFF)");
#endif
}

geo_status geo_csg(geo_csg_op op, const geo_mesh *a, const geo_mesh *b, const geo_csg_options *options,
                   geo_mesh **out, geo_csg_stats *stats)
{
    *out = NULL;
    geo_csg_options defaults;
    memset(&defaults, 0, sizeof defaults);
    if (!options)
        options = &defaults;
    if ((unsigned)op > GEO_CSG_DIFFERENCE)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "csg: unknown operation %d", (int)op);
    double t0 = geo_cpu_seconds();
    bool inward;
    geo_status s = check_solid(a, "A", &inward);
    if (!s)
        s = check_solid(b, "B", &inward);
    if (s)
        return s;
    if (options->backend == GEO_CSG_CGAL)
        s = csg_cgal(op, a, b, out);
    else if (options->backend == GEO_CSG_BSP)
        s = csg_bsp(op, a, b, &options->bsp, out);
    else
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "csg: unknown backend %d", (int)options->backend);
    if (s)
        return s;
    if (stats) {
        memset(stats, 0, sizeof *stats);
        stats->polygons_a = a->face_count;
        stats->polygons_b = b->face_count;
        stats->polygons_out = (*out)->face_count;
        stats->volume_a = fabs(geo_mesh_volume(a));
        stats->volume_b = fabs(geo_mesh_volume(b));
        stats->volume_out = geo_mesh_volume(*out);
        stats->seconds = geo_cpu_seconds() - t0;
    }
    return GEO_OK;
}
