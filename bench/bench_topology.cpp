// bench_topology: libgeo's validate and vertex normals against OpenMesh on a
// ~2M-triangle closed sphere. OpenMesh's peer for validate is building its
// half-edge structure from the face list (add_face, which also detects
// non-manifold input) plus counting boundary edges; for normals it is
// update_normals() on the built mesh. Medians of 5 runs, CPU time.
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <cmath>
#include <cstdio>
#include <vector>

extern "C" {
#include "benchutil.h"
#include "geo/mesh.h"
}

typedef OpenMesh::TriMesh_ArrayKernelT<> OMesh;

static geo_mesh *sphere(uint32_t rings, uint32_t segments)
{
    geo_mesh *m;
    if (geo_mesh_create(NULL, &m))
        std::exit(1);
    uint32_t nv = 2 + (rings - 1) * segments, first;
    if (geo_mesh_add_vertices(m, nv, &first))
        std::exit(1);
    float *p = m->positions;
    p[0] = 0, p[1] = 0, p[2] = 1;
    for (uint32_t i = 1; i < rings; i++)
        for (uint32_t j = 0; j < segments; j++) {
            double th = M_PI * i / rings, ph = 2 * M_PI * j / segments;
            float *q = p + (size_t)(1 + (i - 1) * segments + j) * 3;
            q[0] = (float)(std::sin(th) * std::cos(ph)), q[1] = (float)(std::sin(th) * std::sin(ph));
            q[2] = (float)std::cos(th);
        }
    float *s = p + (size_t)(nv - 1) * 3;
    s[0] = 0, s[1] = 0, s[2] = -1;
    std::vector<uint32_t> idx;
    for (uint32_t j = 0; j < segments; j++)
        idx.insert(idx.end(), {0u, 1 + j, 1 + (j + 1) % segments});
    for (uint32_t i = 0; i + 2 < rings; i++)
        for (uint32_t j = 0; j < segments; j++) {
            uint32_t a = 1 + i * segments + j, b = 1 + i * segments + (j + 1) % segments;
            idx.insert(idx.end(), {a, a + segments, b + segments, a, b + segments, b});
        }
    uint32_t last = 1 + (rings - 2) * segments;
    for (uint32_t j = 0; j < segments; j++)
        idx.insert(idx.end(), {nv - 1, last + (j + 1) % segments, last + j});
    if (geo_mesh_add_faces(m, idx.data(), (uint32_t)(idx.size() / 3), 3))
        std::exit(1);
    return m;
}

static void build(const geo_mesh *m, OMesh &om)
{
    std::vector<OMesh::VertexHandle> vh(m->vertex_count);
    for (uint32_t v = 0; v < m->vertex_count; v++)
        vh[v] = om.add_vertex(OMesh::Point(m->positions[v * 3], m->positions[v * 3 + 1], m->positions[v * 3 + 2]));
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = m->indices + f * 3;
        om.add_face(vh[c[0]], vh[c[1]], vh[c[2]]);
    }
}

int main()
{
    const int runs = 5;
    geo_mesh *m = sphere(1000, 1000);
    std::printf("sphere: %u vertices, %u triangles; medians of %d runs, CPU seconds\n", m->vertex_count,
                m->face_count, runs);
    double geo_validate[runs], om_build[runs], geo_normals[runs], om_normals[runs];
    for (int r = 0; r < runs; r++) {
        double t = geo_cpu_seconds();
        geo_mesh_report rep;
        geo_mesh_validate(m, &rep);
        geo_validate[r] = geo_cpu_seconds() - t;

        t = geo_cpu_seconds();
        {
            OMesh om;
            build(m, om);
            size_t boundary = 0;
            for (auto e : om.edges())
                boundary += om.is_boundary(e);
            om_build[r] = geo_cpu_seconds() - t;
            if (boundary != rep.boundary_edges || om.n_edges() != rep.edges) {
                std::fprintf(stderr, "edge counts disagree: %zu/%zu vs %llu/%llu\n", boundary, om.n_edges(),
                             (unsigned long long)rep.boundary_edges, (unsigned long long)rep.edges);
                return 1;
            }
            om.request_face_normals();
            om.request_vertex_normals();
            t = geo_cpu_seconds();
            om.update_normals();
            om_normals[r] = geo_cpu_seconds() - t;
        }
        geo_normal_options no = geo_normal_options_default();
        t = geo_cpu_seconds();
        geo_mesh_compute_normals(m, &no);
        geo_normals[r] = geo_cpu_seconds() - t;
    }
    double gv = bench_median(geo_validate, runs), ob = bench_median(om_build, runs);
    double gn = bench_median(geo_normals, runs), on = bench_median(om_normals, runs);
    std::printf("%-44s %8.3f\n", "libgeo validate", gv);
    std::printf("%-44s %8.3f   libgeo/OpenMesh %.2fx\n", "OpenMesh build half-edges + boundary count", ob, gv / ob);
    std::printf("%-44s %8.3f\n", "libgeo vertex normals (area, seam-aware)", gn);
    std::printf("%-44s %8.3f   libgeo/OpenMesh %.2fx\n", "OpenMesh update_normals", on, gn / on);
    geo_mesh_destroy(m);
    return 0;
}
