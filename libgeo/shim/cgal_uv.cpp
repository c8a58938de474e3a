// The CGAL packages that build on Eigen, over Surface_mesh with a double
// kernel: LSCM parameterization (geo/cgal_uv.h) and Garland-Heckbert edge
// collapse, the CGAL peer simplifier of geo/lod_peer.h. Kept apart from
// shim/cgal.cpp (exact kernel, CDT, corefinement) so rebuilds stay short,
// and together because each CGAL translation unit costs its own ~20 CPU-s
// of common headers: one file is ~27 CPU-s and 1.0 GB to compile, two were
// ~42 CPU-s.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <new>
#include <vector>

#define CGAL_EIGEN3_ENABLED 1
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_parameterization/LSCM_parameterizer_3.h>
#include <CGAL/Surface_mesh_parameterization/parameterize.h>
#include <CGAL/Surface_mesh_simplification/Edge_collapse_visitor_base.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Constrained_placement.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

extern "C" {
#include "geo/cgal_uv.h"
#include "internal/error.h"
#include "internal/lod_peer.h"
}

namespace {
using Kernel = CGAL::Simple_cartesian<double>;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
using VertexIndex = Mesh::Vertex_index;
namespace SMP = CGAL::Surface_mesh_parameterization;
}

extern "C" geo_status geo_cgal_uv_lscm(geo_mesh *m)
{
    try {
        geo_mesh_report report;
        geo_status s = geo_mesh_validate(m, &report);
        if (s)
            return s;
        if (!report.manifold || report.boundary_edges == 0 || report.euler != 1 || report.components != 1)
            return geo_fail(GEO_ERR_INVALID_DATA,
                            "uv: LSCM needs a disk-like mesh (one component, one boundary, Euler characteristic "
                            "1); this one has %u components, %llu boundary edges, Euler %lld",
                            report.components, (unsigned long long)report.boundary_edges,
                            (long long)report.euler);
        // Only the vertices the faces use enter the Surface_mesh: LSCM's
        // solver numbers the vertices of the border's component, and an
        // isolated vertex ahead of them was written past the end of its
        // arrays. The unused ones are mapped back to UV (0, 0) below.
        Mesh sm;
        std::vector<VertexIndex> vertex(m->vertex_count, Mesh::null_vertex());
        for (uint32_t f = 0; f < m->face_count; f++)
            for (uint32_t k = m->face_offsets[f]; k < m->face_offsets[f + 1]; k++) {
                uint32_t v = m->indices[k];
                if (vertex[v] == Mesh::null_vertex()) {
                    const float *p = m->positions + (size_t)v * 3;
                    vertex[v] = sm.add_vertex(Kernel::Point_3(p[0], p[1], p[2]));
                }
            }
        for (uint32_t f = 0; f < m->face_count; f++) {
            const uint32_t *c = m->indices + m->face_offsets[f];
            uint32_t n = m->face_offsets[f + 1] - m->face_offsets[f];
            for (uint32_t i = 1; i + 1 < n; i++) { // LSCM works on triangles: fan each polygon
                if (c[0] == c[i] || c[i] == c[i + 1] || c[0] == c[i + 1])
                    return geo_fail(GEO_ERR_INVALID_DATA, "uv: face %u repeats a vertex", f);
                const Kernel::Point_3 &a = sm.point(vertex[c[0]]), &b = sm.point(vertex[c[i]]),
                                      &d = sm.point(vertex[c[i + 1]]);
                if (CGAL::collinear(a, b, d))
                    return geo_fail(GEO_ERR_INVALID_DATA,
                                    "uv: face %u has zero area (coincident or collinear corners); LSCM needs "
                                    "every triangle to span an area",
                                    f);
                if (sm.add_face(vertex[c[0]], vertex[c[i]], vertex[c[i + 1]]) == Mesh::null_face())
                    return geo_fail(GEO_ERR_INVALID_DATA, "uv: face %u cannot join a manifold surface", f);
            }
        }
        auto border = CGAL::Polygon_mesh_processing::longest_border(sm).first;
        auto uv = sm.add_property_map<VertexIndex, Kernel::Point_2>("v:uv").first;
        SMP::Error_code err = SMP::parameterize(sm, SMP::LSCM_parameterizer_3<Mesh>(), border, uv);
        if (err != SMP::OK)
            return geo_fail(GEO_ERR_INVALID_DATA, "uv: LSCM failed: %s", SMP::get_error_message(err));
        double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            if (vertex[v] == Mesh::null_vertex())
                continue;
            Kernel::Point_2 q = uv[vertex[v]];
            // the solve of a nearly degenerate patch can return NaN without
            // an error code (and fmin/fmax would pass it over)
            if (!std::isfinite(q.x()) || !std::isfinite(q.y()))
                return geo_fail(GEO_ERR_INVALID_DATA, "uv: LSCM gave a non-finite coordinate at vertex %u (the "
                                                      "surface is too degenerate for the least-squares solve)", v);
            lo[0] = std::fmin(lo[0], q.x()), hi[0] = std::fmax(hi[0], q.x());
            lo[1] = std::fmin(lo[1], q.y()), hi[1] = std::fmax(hi[1], q.y());
        }
        double extent = std::fmax(hi[0] - lo[0], hi[1] - lo[1]);
        if (!(extent > 0) || !std::isfinite(extent))
            return geo_fail(GEO_ERR_INVALID_DATA, "uv: LSCM produced a degenerate map");
        s = geo_mesh_enable_attributes(m, GEO_ATTR_UV);
        if (s)
            return s;
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            if (vertex[v] == Mesh::null_vertex()) {
                m->uvs[(size_t)v * 2 + 0] = m->uvs[(size_t)v * 2 + 1] = 0.0f;
                continue;
            }
            Kernel::Point_2 q = uv[vertex[v]];
            m->uvs[(size_t)v * 2 + 0] = (float)((q.x() - lo[0]) / extent);
            m->uvs[(size_t)v * 2 + 1] = (float)((q.y() - lo[1]) / extent);
        }
        return GEO_OK;
    } catch (const std::bad_alloc &) {
        return geo_fail_oom();
    } catch (const std::exception &e) {
        return geo_fail(GEO_ERR_INVALID_DATA, "uv: LSCM failed: %s", e.what());
    } catch (...) {
        return geo_fail(GEO_ERR_INVALID_DATA, "uv: LSCM failed (unknown exception)");
    }
}

// ---- Garland-Heckbert edge collapse (geo/lod_peer.h) ----

namespace {

using Vertex = Mesh::Vertex_index;
namespace SMS = CGAL::Surface_mesh_simplification;
using PlaneCount = Mesh::Property_map<Vertex, double>;

// The GH plane quadric is an unweighted sum of squared plane distances, so
// cost / planes is the mean square distance; the planes a vertex gathered
// are its incident faces at the start, summed over its collapses.
double rms(double cost, double planes)
{
    return std::sqrt(std::max(0.0, cost) / std::max(planes, 1.0));
}

// Stops at the triangle target (CGAL's own count predicates count edges,
// which equals a face count only on closed meshes) or before the cheapest
// remaining collapse exceeds max_error.
struct Stop {
    const Mesh *mesh;
    size_t target;
    double max_error;
    PlaneCount planes;

    template <typename FT, typename Profile>
    bool operator()(const FT &cost, const Profile &profile, std::size_t, std::size_t) const
    {
        if (mesh->number_of_faces() <= target)
            return true;
        return max_error > 0 && rms(cost, planes[profile.v0()] + planes[profile.v1()]) > max_error;
    }
};

// Carries the plane counts through the collapses and records the worst error.
struct Visitor : SMS::Edge_collapse_visitor_base<Mesh> {
    PlaneCount planes;
    double *worst;
    uint32_t *collapses;
    double pending_cost = 0, pending_planes = 0;

    Visitor(PlaneCount p, double *w, uint32_t *c) : planes(p), worst(w), collapses(c) {}

    template <typename Profile, typename Cost, typename Size>
    void OnSelected(const Profile &profile, const Cost &cost, Size, Size)
    {
        pending_cost = cost ? (double)*cost : 0.0;
        pending_planes = planes[profile.v0()] + planes[profile.v1()];
    }
    template <typename Profile>
    void OnCollapsed(const Profile &, const Vertex &kept)
    {
        planes[kept] = pending_planes;
        *worst = std::max(*worst, rms(pending_cost, pending_planes));
        ++*collapses;
    }
};

} // namespace

extern "C" geo_status geo_cgal_lod_run(geo_lod_peer_job *job)
{
    try {
        Mesh sm;
        std::vector<Vertex> vertex(job->vertex_count);
        for (uint32_t v = 0; v < job->vertex_count; v++) {
            const float *p = job->positions + (size_t)v * 3;
            vertex[v] = sm.add_vertex(Kernel::Point_3(p[0], p[1], p[2]));
        }
        for (uint32_t t = 0; t < job->triangle_count; t++) {
            const uint32_t *c = job->triangles + (size_t)t * 3;
            if (sm.add_face(vertex[c[0]], vertex[c[1]], vertex[c[2]]) == Mesh::null_face())
                return geo_fail(GEO_ERR_INVALID_DATA,
                                "simplify: triangle %u does not fit CGAL's manifold half-edge structure", t);
        }
        PlaneCount planes = sm.add_property_map<Vertex, double>("v:geo_planes", 0.0).first;
        for (auto f : sm.faces())
            for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm))
                planes[v] += 1;

        Stop stop{&sm, (size_t)job->target_triangles, job->max_error, planes};
        Visitor visitor(planes, &job->error, &job->collapses);
        SMS::GarlandHeckbert_plane_policies<Mesh, Kernel> policies(sm);
        if (job->lock_border) {
            // Border edges are constrained (never collapsed) and a collapse
            // touching a constrained vertex keeps that vertex's position.
            auto constrained = sm.add_property_map<Mesh::Edge_index, bool>("e:geo_constrained", false).first;
            std::vector<bool> on_border(sm.number_of_vertices(), false);
            for (auto e : sm.edges())
                if (sm.is_border(e)) {
                    constrained[e] = true;
                    on_border[sm.vertex(e, 0)] = on_border[sm.vertex(e, 1)] = true;
                }
            job->locked_vertices = (uint32_t)std::count(on_border.begin(), on_border.end(), true);
            SMS::Constrained_placement<SMS::GarlandHeckbert_plane_policies<Mesh, Kernel>, decltype(constrained)>
                placement(constrained, policies);
            SMS::edge_collapse(sm, stop,
                               CGAL::parameters::get_cost(policies.get_cost())
                                   .get_placement(placement)
                                   .edge_is_constrained_map(constrained)
                                   .visitor(visitor));
        } else {
            SMS::edge_collapse(sm, stop,
                               CGAL::parameters::get_cost(policies.get_cost())
                                   .get_placement(policies.get_placement())
                                   .visitor(visitor));
        }
        sm.collect_garbage();

        job->out_vertex_count = (uint32_t)sm.number_of_vertices();
        job->out_triangle_count = (uint32_t)sm.number_of_faces();
        job->out_positions = (float *)std::malloc(((size_t)job->out_vertex_count + 1) * 3 * sizeof(float));
        job->out_triangles = (uint32_t *)std::malloc(((size_t)job->out_triangle_count + 1) * 3 * sizeof(uint32_t));
        if (!job->out_positions || !job->out_triangles)
            return geo_fail_oom();
        for (auto v : sm.vertices()) {
            const Kernel::Point_3 &p = sm.point(v);
            for (int k = 0; k < 3; k++)
                job->out_positions[(size_t)v.idx() * 3 + k] = (float)p[k];
        }
        size_t n = 0;
        for (auto f : sm.faces())
            for (auto v : CGAL::vertices_around_face(sm.halfedge(f), sm))
                job->out_triangles[n++] = (uint32_t)v.idx();
        return GEO_OK;
    } catch (const std::bad_alloc &) {
        return geo_fail_oom();
    } catch (const std::exception &e) {
        return geo_fail(GEO_ERR_INVALID_DATA, "simplify: CGAL's edge collapse failed: %s", e.what());
    } catch (...) {
        return geo_fail(GEO_ERR_INVALID_DATA, "simplify: CGAL's edge collapse failed (unknown exception)");
    }
}
