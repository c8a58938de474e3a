// OpenMesh's Decimater as a peer of geo_lod_simplify (geo/lod_peer.h):
// ModQuadric orders the halfedge collapses by their quadric error,
// ModNormalFlipping refuses those that flip a face.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <new>
#include <vector>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

extern "C" {
#include "internal/error.h"
#include "internal/lod_peer.h"
}

namespace {

using Mesh = OpenMesh::TriMesh_ArrayKernelT<>;

// ModQuadric itself, plus what it does not keep: the area its quadric
// gathered per vertex (its planes are area-weighted), so a collapse's cost
// converts to an RMS plane distance comparable with libgeo's error, which
// then bounds the collapses (max_error) and is reported.
class ModQuadricMeasured : public OpenMesh::Decimater::ModQuadricT<Mesh>
{
public:
    using Quadric = OpenMesh::Decimater::ModQuadricT<Mesh>;
    using Handle = OpenMesh::Decimater::ModHandleT<ModQuadricMeasured>;

    explicit ModQuadricMeasured(Mesh &mesh) : Quadric(mesh) { mesh.add_property(area_); }
    ~ModQuadricMeasured() override { mesh().remove_property(area_); }

    void set_limit(double max_rms) { max_rms_ = max_rms; }
    double worst() const { return worst_; }

    void initialize() override
    {
        Quadric::initialize();
        Mesh &m = mesh();
        for (auto v : m.vertices())
            m.property(area_, v) = 0;
        for (auto f : m.faces()) {
            auto fv = m.fv_iter(f);
            auto a = *fv, b = *++fv, c = *++fv;
            OpenMesh::Vec3d pa = OpenMesh::vector_cast<OpenMesh::Vec3d>(m.point(a));
            OpenMesh::Vec3d pb = OpenMesh::vector_cast<OpenMesh::Vec3d>(m.point(b));
            OpenMesh::Vec3d pc = OpenMesh::vector_cast<OpenMesh::Vec3d>(m.point(c));
            double area = 0.5 * ((pb - pa) % (pc - pa)).norm();
            m.property(area_, a) += area;
            m.property(area_, b) += area;
            m.property(area_, c) += area;
        }
        worst_ = 0;
    }

    float collapse_priority(const CollapseInfo &ci) override
    {
        float cost = Quadric::collapse_priority(ci);
        if (cost < 0 || max_rms_ <= 0)
            return cost;
        return rms(ci, cost) > max_rms_ ? float(ILLEGAL_COLLAPSE) : cost;
    }

    void preprocess_collapse(const CollapseInfo &ci) override
    {
        float cost = Quadric::collapse_priority(ci);
        if (cost >= 0)
            worst_ = std::max(worst_, rms(ci, cost));
        Quadric::preprocess_collapse(ci);
    }

    void postprocess_collapse(const CollapseInfo &ci) override
    {
        Quadric::postprocess_collapse(ci);
        mesh().property(area_, ci.v1) += mesh().property(area_, ci.v0);
    }

private:
    double rms(const CollapseInfo &ci, float cost) const
    {
        double area = mesh().property(area_, ci.v0) + mesh().property(area_, ci.v1);
        return std::sqrt(std::max(0.0, (double)cost) / std::max(area, 1e-300));
    }
    // ModBaseT's accessor is non-const; rms() only reads through it.
    Mesh &mesh() const { return const_cast<ModQuadricMeasured *>(this)->Quadric::mesh(); }

    OpenMesh::VPropHandleT<double> area_;
    double max_rms_ = 0, worst_ = 0;
};

} // namespace

extern "C" geo_status geo_openmesh_lod_run(geo_lod_peer_job *job)
{
    try {
        Mesh mesh;
        mesh.request_vertex_status();
        mesh.request_edge_status();
        mesh.request_face_status();
        std::vector<Mesh::VertexHandle> vertex(job->vertex_count);
        for (uint32_t v = 0; v < job->vertex_count; v++) {
            const float *p = job->positions + (size_t)v * 3;
            vertex[v] = mesh.add_vertex(Mesh::Point(p[0], p[1], p[2]));
        }
        for (uint32_t t = 0; t < job->triangle_count; t++) {
            const uint32_t *c = job->triangles + (size_t)t * 3;
            if (!mesh.add_face(vertex[c[0]], vertex[c[1]], vertex[c[2]]).is_valid())
                return geo_fail(GEO_ERR_INVALID_DATA, "simplify: triangle %u does not fit OpenMesh's manifold "
                                                      "half-edge structure", t);
        }
        if (job->lock_border)
            for (auto v : mesh.vertices())
                if (mesh.is_boundary(v)) {
                    mesh.status(v).set_locked(true);
                    job->locked_vertices++;
                }

        // ModNormalFlipping needs face normals and prints a notice when it
        // has to compute them itself.
        mesh.request_face_normals();
        mesh.update_face_normals();
        OpenMesh::Decimater::DecimaterT<Mesh> decimater(mesh);
        ModQuadricMeasured::Handle quadric;
        OpenMesh::Decimater::ModNormalFlippingT<Mesh>::Handle flipping;
        decimater.add(quadric);
        decimater.add(flipping);
        decimater.module(quadric).set_limit(job->max_error);
        if (!decimater.initialize())
            return geo_fail(GEO_ERR_INVALID_DATA, "simplify: OpenMesh's decimater did not initialise");
        // A face target of 0 runs until no collapse is legal (max_error decides).
        job->collapses = (uint32_t)decimater.decimate_to_faces(0, (size_t)job->target_triangles);
        job->error = decimater.module(quadric).worst();
        mesh.garbage_collection();

        job->out_vertex_count = (uint32_t)mesh.n_vertices();
        job->out_triangle_count = (uint32_t)mesh.n_faces();
        job->out_positions = (float *)std::malloc(((size_t)job->out_vertex_count + 1) * 3 * sizeof(float));
        job->out_triangles = (uint32_t *)std::malloc(((size_t)job->out_triangle_count + 1) * 3 * sizeof(uint32_t));
        if (!job->out_positions || !job->out_triangles)
            return geo_fail_oom();
        for (auto v : mesh.vertices()) {
            const Mesh::Point &p = mesh.point(v);
            for (int k = 0; k < 3; k++)
                job->out_positions[(size_t)v.idx() * 3 + k] = p[k];
        }
        size_t n = 0;
        for (auto f : mesh.faces())
            for (auto v : mesh.fv_range(f))
                job->out_triangles[n++] = (uint32_t)v.idx();
        return GEO_OK;
    } catch (const std::bad_alloc &) {
        return geo_fail_oom();
    } catch (const std::exception &e) {
        return geo_fail(GEO_ERR_INVALID_DATA, "simplify: OpenMesh failed: %s", e.what());
    } catch (...) {
        return geo_fail(GEO_ERR_INVALID_DATA, "simplify: OpenMesh failed (unknown exception)");
    }
}
