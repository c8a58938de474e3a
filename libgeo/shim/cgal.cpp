// The CGAL backend behind geo/cgal.h: exact orientation predicates,
// constrained Delaunay triangulation of polygons with holes, and
// corefinement booleans. This is the only translation unit that includes
// CGAL (each one costs ~40 CPU-s and 1.5 GB to compile).
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <list>
#include <new>
#include <unordered_map>
#include <vector>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Spatial_sort_traits_adapter_2.h>
#include <CGAL/spatial_sort.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>

#include "geo/cgal.h"

extern "C" {
#include "internal/alloc.h"
#include "internal/error.h"
}

namespace {

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;

int sign_of(CGAL::Orientation o)
{
    return o == CGAL::POSITIVE ? 1 : o == CGAL::NEGATIVE ? -1 : 0;
}

// ---- CDT ------------------------------------------------------------------

struct VertexInfo {
    uint32_t index = UINT32_MAX; // input point index; UINT32_MAX for intersection points
};
struct FaceInfo {
    int nesting_level = -1; // constrained edges crossed from the unbounded face
    bool in_domain() const { return nesting_level % 2 == 1; }
};

typedef CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, K> Vb;
typedef CGAL::Triangulation_face_base_with_info_2<FaceInfo, K> Fbb;
typedef CGAL::Constrained_triangulation_face_base_2<K, Fbb> Fb;
typedef CGAL::Triangulation_data_structure_2<Vb, Fb> Tds;
// Exact_predicates_tag: crossing constraints (invalid polygons) get an
// intersection vertex instead of an exception.
typedef CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag> CDT;

// Crossing points the CDT may add beyond one per corner.
constexpr int CDT_EXTRA_CROSSINGS = 1 << 20;

// How many ring segments run along each constrained edge: rings that share
// an edge (a hole on the outline, two holes side by side) put two there.
typedef std::unordered_map<uint64_t, int> EdgeCounts;

uint64_t edge_key(CDT::Vertex_handle a, CDT::Vertex_handle b)
{
    uint64_t i = a->info().index, j = b->info().index;
    return i < j ? (i << 32 | j) : (j << 32 | i);
}

// Counts the CDT edges along segment a-b (split by points lying on it).
// Returns false when the walk cannot follow the segment (a crossing
// constraint moved an intersection point off it).
bool count_segment(const CDT &cdt, CDT::Vertex_handle a, CDT::Vertex_handle b, EdgeCounts &counts)
{
    for (int guard = 0; a != b && guard < 1 << 20; guard++) {
        CDT::Vertex_handle w;
        CDT::Face_handle f;
        int i;
        if (!cdt.includes_edge(a, b, w, f, i))
            return false;
        counts[edge_key(a, w)]++;
        a = w;
    }
    return a == b;
}

// Flood fill from the unbounded face: crossing a constrained edge adds the
// number of ring segments along it, so the even-odd rule decides inside
// (outline, island in a hole, ...) whatever the rings' winding, and rings
// sharing edges cancel there.
void mark_domains(CDT &cdt, const EdgeCounts &counts)
{
    for (CDT::Face_handle f : cdt.all_face_handles())
        f->info().nesting_level = -1;
    std::list<CDT::Edge> border;
    std::vector<CDT::Face_handle> queue;
    auto fill = [&](CDT::Face_handle start, int level) {
        if (start->info().nesting_level != -1)
            return;
        queue.clear();
        queue.push_back(start);
        while (!queue.empty()) {
            CDT::Face_handle f = queue.back();
            queue.pop_back();
            if (f->info().nesting_level != -1)
                continue;
            f->info().nesting_level = level;
            for (int i = 0; i < 3; i++) {
                CDT::Edge e(f, i);
                CDT::Face_handle n = f->neighbor(i);
                if (n->info().nesting_level == -1) {
                    if (cdt.is_constrained(e))
                        border.push_back(e);
                    else
                        queue.push_back(n);
                }
            }
        }
    };
    fill(cdt.infinite_face(), 0);
    while (!border.empty()) {
        CDT::Edge e = border.front();
        border.pop_front();
        CDT::Face_handle n = e.first->neighbor(e.second);
        if (n->info().nesting_level != -1)
            continue;
        CDT::Vertex_handle a = e.first->vertex(CDT::cw(e.second)), b = e.first->vertex(CDT::ccw(e.second));
        auto it = counts.find(edge_key(a, b));
        int crossing = it != counts.end() ? it->second : 1;
        fill(n, e.first->info().nesting_level + crossing);
    }
}

// ---- booleans -------------------------------------------------------------

typedef CGAL::Surface_mesh<K::Point_3> Mesh;
namespace PMP = CGAL::Polygon_mesh_processing;

geo_status build_mesh(const float *positions, uint32_t vertex_count, const uint32_t *triangles,
                      uint32_t triangle_count, const char *name, Mesh &mesh)
{
    // Only the vertices some triangle uses enter the Surface_mesh: an
    // isolated vertex has no halfedge, and the volume tests behind
    // does_bound_a_volume walk every vertex's halfedge (a crash, not an
    // error, with CGAL's assertions compiled out).
    if (triangle_count == 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: mesh has no triangles", name);
    std::vector<Mesh::Vertex_index> v(vertex_count, Mesh::null_vertex());
    for (uint32_t t = 0; t < triangle_count; t++) {
        uint32_t a = triangles[3 * t], b = triangles[3 * t + 1], c = triangles[3 * t + 2];
        if (a >= vertex_count || b >= vertex_count || c >= vertex_count)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: triangle %u indexes a missing vertex", name, t);
        if (a == b || b == c || a == c)
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: triangle %u repeats a vertex", name, t);
        for (uint32_t i : {a, b, c})
            if (v[i] == Mesh::null_vertex())
                v[i] = mesh.add_vertex(K::Point_3(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]));
        if (mesh.add_face(v[a], v[b], v[c]) == Mesh::null_face())
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: triangle %u makes the mesh non-manifold", name, t);
    }
    if (!CGAL::is_closed(mesh))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: mesh is not closed", name);
    for (Mesh::Face_index f : mesh.faces()) {
        Mesh::Halfedge_index h = mesh.halfedge(f);
        if (CGAL::collinear(mesh.point(mesh.source(h)), mesh.point(mesh.target(h)),
                            mesh.point(mesh.target(mesh.next(h)))))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: triangle %u has zero area (collinear corners)", name,
                            (uint32_t)f);
    }
    if (PMP::does_self_intersect(mesh))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: mesh intersects itself", name);
    if (!PMP::does_bound_a_volume(mesh))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: mesh does not bound a volume", name);
    return GEO_OK;
}

} // namespace

extern "C" int geo_cgal_orient3d(const double a[3], const double b[3], const double c[3], const double d[3])
{
    try {
        return sign_of(CGAL::orientation(K::Point_3(a[0], a[1], a[2]), K::Point_3(b[0], b[1], b[2]),
                                         K::Point_3(c[0], c[1], c[2]), K::Point_3(d[0], d[1], d[2])));
    } catch (...) {
        return 0; // no exception may cross into C; a failed predicate reads as degenerate
    }
}

extern "C" int geo_cgal_orient2d(const double a[2], const double b[2], const double c[2])
{
    try {
        return sign_of(CGAL::orientation(K::Point_2(a[0], a[1]), K::Point_2(b[0], b[1]), K::Point_2(c[0], c[1])));
    } catch (...) {
        return 0;
    }
}

extern "C" geo_status geo_cgal_cdt(const double *xy, const uint32_t *ring_offsets, uint32_t ring_count,
                                   const geo_allocator *allocator, uint32_t **triangles_out,
                                   uint32_t *triangle_count, double **points_out, uint32_t *point_count)
{
    *triangles_out = nullptr;
    *points_out = nullptr;
    *triangle_count = *point_count = 0;
    try {
        CDT cdt;
        uint32_t total = ring_count ? ring_offsets[ring_count] : 0;
        std::vector<CDT::Vertex_handle> handles(total);
        // Points inserted in CGAL's spatial order (a Hilbert curve over a
        // shuffle, "biased randomized insertion order", from a fixed seed so
        // the same input gives the same triangulation): in ring order, points
        // along a long straight edge make each insertion flip O(n) edges.
        std::vector<K::Point_2> points(total);
        std::vector<std::ptrdiff_t> order(total);
        for (uint32_t i = 0; i < total; i++) {
            points[i] = K::Point_2(xy[2 * i], xy[2 * i + 1]);
            order[i] = i;
        }
        if (total)
            CGAL::spatial_sort(order.begin(), order.end(),
                               CGAL::Spatial_sort_traits_adapter_2<K, K::Point_2 *>(points.data()));
        CDT::Face_handle hint;
        for (std::ptrdiff_t i : order) {
            CDT::Vertex_handle v = cdt.insert(points[i], hint);
            if (v->info().index == UINT32_MAX || (uint32_t)i < v->info().index)
                v->info().index = (uint32_t)i; // a repeated point keeps its first index
            handles[i] = v;
            if (cdt.dimension() == 2)
                hint = v->face();
        }
        // Points that are all coincident or collinear span no area: there
        // is nothing to triangulate, and the constraint and flood-fill
        // passes below assume a 2D triangulation (a crash otherwise, with
        // CGAL's assertions compiled out). No triangles, as ear clipping
        // gives; the caller counts the polygon as degenerate.
        const bool flat = cdt.dimension() < 2;
        if (flat)
            ring_count = 0;
        // Every crossing of two ring segments adds a point; a polygon of
        // random points crosses itself ~n^2/10 times, so past a number of
        // crossings linear in the corners the polygon is refused instead
        // of taking quadratic time and memory.
        const size_t crossing_limit = (size_t)total + CDT_EXTRA_CROSSINGS;
        const size_t vertex_limit = cdt.number_of_vertices() + crossing_limit;
        for (uint32_t r = 0; r < ring_count; r++) {
            uint32_t s = ring_offsets[r], e = ring_offsets[r + 1];
            for (uint32_t i = s; i < e; i++) {
                uint32_t j = i + 1 < e ? i + 1 : s;
                if (handles[i] != handles[j])
                    cdt.insert_constraint(handles[i], handles[j]);
                if (cdt.number_of_vertices() > vertex_limit)
                    return geo_fail(GEO_ERR_INVALID_DATA,
                                    "polygon: its rings cross in more than %zu places (as many as its %u corners "
                                    "plus %d), too many to triangulate; ring %u crosses at edge %u",
                                    crossing_limit, total, CDT_EXTRA_CROSSINGS, r, i - s);
            }
        }
        uint32_t next_index = total;
        std::vector<double> extra;
        for (CDT::Vertex_handle v : cdt.finite_vertex_handles())
            if (v->info().index == UINT32_MAX) {
                v->info().index = next_index++;
                extra.push_back(v->point().x());
                extra.push_back(v->point().y());
            }
        EdgeCounts counts;
        counts.reserve(2 * (size_t)total);
        for (uint32_t r = 0; r < ring_count; r++) {
            uint32_t s = ring_offsets[r], e = ring_offsets[r + 1];
            for (uint32_t i = s; i < e; i++) {
                uint32_t j = i + 1 < e ? i + 1 : s;
                if (handles[i] != handles[j])
                    count_segment(cdt, handles[i], handles[j], counts);
            }
        }
        if (!flat)
            mark_domains(cdt, counts);
        std::vector<uint32_t> tris;
        for (CDT::Face_handle f : cdt.finite_face_handles())
            if (f->info().in_domain())
                for (int k = 0; k < 3; k++)
                    tris.push_back(f->vertex(k)->info().index);
        // the results leave the shim through the caller's allocator
        const size_t t_bytes = tris.size() * sizeof(uint32_t), p_bytes = (size_t)next_index * 2 * sizeof(double);
        uint32_t *t = static_cast<uint32_t *>(geo_alloc(allocator, t_bytes));
        double *p = static_cast<double *>(geo_alloc(allocator, p_bytes));
        if (!t || !p) {
            geo_free(allocator, t, t_bytes);
            geo_free(allocator, p, p_bytes);
            return geo_fail_oom();
        }
        if (!tris.empty())
            std::memcpy(t, tris.data(), tris.size() * sizeof(uint32_t));
        if (total)
            std::memcpy(p, xy, (size_t)total * 2 * sizeof(double));
        if (!extra.empty())
            std::memcpy(p + 2 * (size_t)total, extra.data(), extra.size() * sizeof(double));
        *triangles_out = t;
        *triangle_count = (uint32_t)(tris.size() / 3);
        *points_out = p;
        *point_count = next_index;
        return GEO_OK;
    } catch (const std::bad_alloc &) {
        return geo_fail_oom();
    } catch (const std::exception &e) {
        return geo_fail(GEO_ERR_INVALID_DATA, "constrained Delaunay triangulation failed: %s", e.what());
    } catch (...) {
        return geo_fail(GEO_ERR_INVALID_DATA, "constrained Delaunay triangulation failed (unknown exception)");
    }
}

extern "C" geo_status geo_cgal_boolean(int op, const float *a_positions, uint32_t a_vertex_count,
                                       const uint32_t *a_triangles, uint32_t a_triangle_count,
                                       const float *b_positions, uint32_t b_vertex_count,
                                       const uint32_t *b_triangles, uint32_t b_triangle_count,
                                       const geo_allocator *allocator, double **out_positions,
                                       uint32_t *out_vertex_count,
                                       uint32_t **out_triangles, uint32_t *out_triangle_count)
{
    *out_positions = nullptr;
    *out_triangles = nullptr;
    *out_vertex_count = *out_triangle_count = 0;
    if (op < 0 || op > 2)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "boolean: unknown operation %d", op);
    try {
        Mesh a, b, out;
        geo_status s = build_mesh(a_positions, a_vertex_count, a_triangles, a_triangle_count, "A", a);
        if (s)
            return s;
        s = build_mesh(b_positions, b_vertex_count, b_triangles, b_triangle_count, "B", b);
        if (s)
            return s;
        bool ok = op == 0   ? PMP::corefine_and_compute_union(a, b, out)
                  : op == 1 ? PMP::corefine_and_compute_intersection(a, b, out)
                            : PMP::corefine_and_compute_difference(a, b, out);
        if (!ok)
            return geo_fail(GEO_ERR_INVALID_DATA, "boolean: corefinement could not produce a valid result");
        PMP::triangulate_faces(out);
        out.collect_garbage();
        size_t nv = out.number_of_vertices(), nf = out.number_of_faces();
        const size_t p_bytes = nv * 3 * sizeof(double), t_bytes = nf * 3 * sizeof(uint32_t);
        double *p = static_cast<double *>(geo_alloc(allocator, p_bytes));
        uint32_t *t = static_cast<uint32_t *>(geo_alloc(allocator, t_bytes));
        if (!p || !t) {
            geo_free(allocator, p, p_bytes);
            geo_free(allocator, t, t_bytes);
            return geo_fail_oom();
        }
        for (Mesh::Vertex_index v : out.vertices()) {
            const K::Point_3 &q = out.point(v);
            p[3 * (size_t)v] = q.x();
            p[3 * (size_t)v + 1] = q.y();
            p[3 * (size_t)v + 2] = q.z();
        }
        size_t k = 0;
        for (Mesh::Face_index f : out.faces()) {
            int corner = 0;
            for (Mesh::Vertex_index v : CGAL::vertices_around_face(out.halfedge(f), out))
                if (corner < 3)
                    t[3 * k + corner++] = (uint32_t)v;
            k++;
        }
        *out_positions = p;
        *out_vertex_count = (uint32_t)nv;
        *out_triangles = t;
        *out_triangle_count = (uint32_t)k;
        return GEO_OK;
    } catch (const std::bad_alloc &) {
        return geo_fail_oom();
    } catch (const std::exception &e) {
        return geo_fail(GEO_ERR_INVALID_DATA, "boolean failed: %s", e.what());
    } catch (...) {
        return geo_fail(GEO_ERR_INVALID_DATA, "boolean failed (unknown exception)");
    }
}
