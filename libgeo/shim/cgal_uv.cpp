// LSCM parameterization through CGAL, behind the C API in geo/cgal_uv.h.
// Its own translation unit: CGAL's parameterization headers are heavy, and
// keeping them apart from the other CGAL code keeps rebuilds short.
#include <cmath>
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

extern "C" {
#include "geo/cgal_uv.h"
#include "internal/error.h"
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
        Mesh sm;
        std::vector<VertexIndex> vertex(m->vertex_count);
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            const float *p = m->positions + (size_t)v * 3;
            vertex[v] = sm.add_vertex(Kernel::Point_3(p[0], p[1], p[2]));
        }
        std::vector<VertexIndex> corners;
        for (uint32_t f = 0; f < m->face_count; f++) {
            const uint32_t *c = m->indices + m->face_offsets[f];
            uint32_t n = m->face_offsets[f + 1] - m->face_offsets[f];
            for (uint32_t i = 1; i + 1 < n; i++) { // LSCM works on triangles: fan each polygon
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
            Kernel::Point_2 q = uv[vertex[v]];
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
            Kernel::Point_2 q = uv[vertex[v]];
            m->uvs[(size_t)v * 2 + 0] = (float)((q.x() - lo[0]) / extent);
            m->uvs[(size_t)v * 2 + 1] = (float)((q.y() - lo[1]) / extent);
        }
        return GEO_OK;
    } catch (const std::bad_alloc &) {
        return geo_fail_oom();
    } catch (const std::exception &e) {
        return geo_fail(GEO_ERR_INVALID_DATA, "uv: LSCM failed: %s", e.what());
    }
}
