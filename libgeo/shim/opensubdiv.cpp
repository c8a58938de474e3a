// OpenSubdiv shim: uniform Catmull-Clark / Loop refinement with Far, exposed
// through geo/opensubdiv.h. Options match the C implementation in
// subdivide.c (smooth boundary curves pinned at single-face corners is
// VTX_BOUNDARY_EDGE_AND_CORNER; bilinear face-varying UVs is FVAR_LINEAR_ALL).
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

#include "geo/opensubdiv.h"

extern "C" {
#include "internal/error.h"
}

namespace {

using namespace OpenSubdiv;

template <int N> struct Value {
    float v[N];
    void Clear(void * = nullptr) {
        for (int i = 0; i < N; i++)
            v[i] = 0.0f;
    }
    void AddWithWeight(Value const &src, float weight) {
        for (int i = 0; i < N; i++)
            v[i] += weight * src.v[i];
    }
};
using Point = Value<3>;
using UV = Value<2>;

geo_status refine(int scheme, uint32_t level, bool limit, uint32_t vertex_count, const float *positions,
                  uint32_t face_count, const uint32_t *face_offsets, const uint32_t *indices, const float *corner_uvs,
                  geo_subdivision_result *out) {
    using Descriptor = Far::TopologyDescriptor;
    uint32_t corners = face_offsets[face_count];
    std::vector<int> sizes(face_count), verts(indices, indices + corners), uv_index;
    for (uint32_t f = 0; f < face_count; f++)
        sizes[f] = (int)(face_offsets[f + 1] - face_offsets[f]);
    Descriptor desc;
    desc.numVertices = (int)vertex_count;
    desc.numFaces = (int)face_count;
    desc.numVertsPerFace = sizes.data();
    desc.vertIndicesPerFace = verts.data();
    Descriptor::FVarChannel channel;
    if (corner_uvs) {
        uv_index.resize(corners);
        for (uint32_t c = 0; c < corners; c++)
            uv_index[c] = (int)c;
        channel.numValues = (int)corners;
        channel.valueIndices = uv_index.data();
        desc.numFVarChannels = 1;
        desc.fvarChannels = &channel;
    }
    Sdc::Options sdc;
    sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
    sdc.SetFVarLinearInterpolation(Sdc::Options::FVAR_LINEAR_ALL);
    Far::TopologyRefinerFactory<Descriptor>::Options fo(scheme == 1 ? Sdc::SCHEME_LOOP : Sdc::SCHEME_CATMARK, sdc);
    Far::TopologyRefiner *refiner = Far::TopologyRefinerFactory<Descriptor>::Create(desc, fo);
    if (!refiner)
        return geo_fail(GEO_ERR_INVALID_DATA, "subdivide: OpenSubdiv rejected the topology");
    Far::TopologyRefiner::UniformOptions uo((int)level);
    uo.fullTopologyInLastLevel = limit;
    refiner->RefineUniform(uo);

    // Two buffers, ping-pong: only the previous level is ever needed.
    std::vector<Point> a(positions ? vertex_count : 0), b;
    std::memcpy(a.data(), positions, (size_t)vertex_count * sizeof(Point));
    std::vector<UV> ua, ub;
    if (corner_uvs) {
        ua.resize(corners);
        std::memcpy(ua.data(), corner_uvs, (size_t)corners * sizeof(UV));
    }
    Far::PrimvarRefiner primvar(*refiner);
    for (int l = 1; l <= (int)level; l++) {
        b.resize((size_t)refiner->GetLevel(l).GetNumVertices());
        Point *src = a.data(), *dst = b.data();
        primvar.Interpolate(l, src, dst);
        a.swap(b);
        if (corner_uvs) {
            ub.resize((size_t)refiner->GetLevel(l).GetNumFVarValues(0));
            UV *usrc = ua.data(), *udst = ub.data();
            primvar.InterpolateFaceVarying(l, usrc, udst, 0);
            ua.swap(ub);
        }
    }
    Far::TopologyLevel const &last = refiner->GetLevel((int)level);
    uint32_t nv = (uint32_t)last.GetNumVertices(), nf = (uint32_t)last.GetNumFaces();
    std::memset(out, 0, sizeof *out);
    out->vertex_count = nv;
    out->face_count = nf;
    out->positions = (float *)std::malloc((size_t)nv * 12 + 4);
    out->face_offsets = (uint32_t *)std::malloc(((size_t)nf + 1) * 4);
    size_t nc = 0;
    for (uint32_t f = 0; f < nf; f++)
        nc += (size_t)last.GetFaceVertices((int)f).size();
    out->indices = (uint32_t *)std::malloc(nc * 4 + 4);
    if (limit)
        out->normals = (float *)std::malloc((size_t)nv * 12 + 4);
    if (corner_uvs)
        out->corner_uvs = (float *)std::malloc(nc * 8 + 4);
    if (!out->positions || !out->face_offsets || !out->indices || (limit && !out->normals) ||
        (corner_uvs && !out->corner_uvs)) {
        delete refiner;
        geo_subdivision_result_free(out);
        return geo_fail(GEO_ERR_OUT_OF_MEMORY, "out of memory");
    }
    if (limit) {
        // OpenSubdiv's limit tangent masks assume a manifold fan of faces
        // around each vertex: at a non-manifold one they write past their
        // mask (a crease vertex with more faces than its fan).
        for (uint32_t v = 0; v < nv; v++)
            if (last.IsVertexNonManifold((int)v)) {
                delete refiner;
                geo_subdivision_result_free(out);
                return geo_fail(GEO_ERR_UNSUPPORTED, "subdivide: OpenSubdiv's limit surface is not defined at "
                                                     "non-manifold vertices (the builtin backend takes them)");
            }
        std::vector<Point> pos(nv), du(nv), dv(nv);
        Point *src = a.data(), *p = pos.data(), *t1 = du.data(), *t2 = dv.data();
        primvar.Limit(src, p, t1, t2);
        for (uint32_t v = 0; v < nv; v++) {
            const float *x = du[v].v, *y = dv[v].v;
            float n[3] = {x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]};
            float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            float inv = len > 0 ? 1.0f / len : 0.0f;
            for (int d = 0; d < 3; d++)
                n[d] *= inv;
            // Tangents of a mesh near float's range overflow the float cross
            // product (an infinite length, NaN normals) or underflow it (a
            // zero one): such vertices are redone in double.
            if (!(len > 0) || !std::isfinite(len)) {
                double m[3] = {(double)x[1] * y[2] - (double)x[2] * y[1], (double)x[2] * y[0] - (double)x[0] * y[2],
                               (double)x[0] * y[1] - (double)x[1] * y[0]};
                double l = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
                for (int d = 0; d < 3; d++)
                    n[d] = l > 0 && std::isfinite(l) ? (float)(m[d] / l) : 0.0f;
            }
            for (int d = 0; d < 3; d++) {
                out->positions[v * 3 + d] = pos[v].v[d];
                out->normals[v * 3 + d] = n[d];
            }
        }
    } else {
        std::memcpy(out->positions, a.data(), (size_t)nv * 12);
    }
    // OpenSubdiv refines in float: the weighted sums of coordinates near
    // FLT_MAX overflow it. Such a surface is refused, not handed back with
    // infinite points.
    for (size_t i = 0; i < (size_t)nv * 3; i++)
        if (!std::isfinite(out->positions[i])) {
            delete refiner;
            geo_subdivision_result_free(out);
            return geo_fail(GEO_ERR_INVALID_DATA,
                            "subdivide: refined vertex %zu does not fit in float (coordinates too near FLT_MAX)",
                            i / 3);
        }
    size_t c = 0;
    out->face_offsets[0] = 0;
    for (uint32_t f = 0; f < nf; f++) {
        Far::ConstIndexArray fv = last.GetFaceVertices((int)f);
        Far::ConstIndexArray fuv;
        if (corner_uvs)
            fuv = last.GetFaceFVarValues((int)f, 0);
        for (int k = 0; k < fv.size(); k++, c++) {
            out->indices[c] = (uint32_t)fv[k];
            if (corner_uvs) {
                out->corner_uvs[c * 2] = ua[(size_t)fuv[k]].v[0];
                out->corner_uvs[c * 2 + 1] = ua[(size_t)fuv[k]].v[1];
            }
        }
        out->face_offsets[f + 1] = (uint32_t)c;
    }
    delete refiner;
    return GEO_OK;
}

} // namespace

extern "C" bool geo_opensubdiv_available(void) { return true; }

extern "C" geo_status geo_opensubdiv_refine(int scheme, uint32_t level, bool limit, uint32_t vertex_count,
                                            const float *positions, uint32_t face_count, const uint32_t *face_offsets,
                                            const uint32_t *indices, const float *corner_uvs,
                                            geo_subdivision_result *out) {
    try {
        return refine(scheme, level, limit, vertex_count, positions, face_count, face_offsets, indices, corner_uvs,
                      out);
    } catch (const std::bad_alloc &) {
        return geo_fail(GEO_ERR_OUT_OF_MEMORY, "out of memory");
    } catch (...) {
        return geo_fail(GEO_ERR_INVALID_DATA, "subdivide: OpenSubdiv failed");
    }
}
