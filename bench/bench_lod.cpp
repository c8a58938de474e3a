// bench_lod: quadric edge-collapse simplification, libgeo against
// meshoptimizer (meshopt_simplify), CGAL (Surface_mesh_simplification with
// Garland-Heckbert plane policies) and OpenMesh (Decimater with ModQuadric +
// ModNormalFlipping), on CGAL's real meshes at 50%, 10% and 1%.
//
// Every (mesh, ratio, library) runs in its own forked child: it loads the
// mesh, simplifies it REPS times, reports the median CPU time (user+sys of
// the simplification call alone) and writes its last result; the parent
// reads the child's peak RSS from wait4 and measures the result's quality
// with geo_mesh_compare (the same measure for every library): Hausdorff and
// RMS distance relative to the bounding-box diagonal, and normal flips.

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_ratio_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <meshoptimizer.h>

extern "C" {
#include "benchutil.h"
#include "geo/compare.h"
#include "geo/io.h"
#include "geo/lod.h"
#include "geo/mesh.h"
#include "geo/subdivide.h"
}

namespace {

const int kReps = 5;
const char *const kPeers[] = {"libgeo", "meshopt", "cgal_gh", "openmesh"};

geo_mesh *make_mesh(const std::vector<float> &pos, const std::vector<uint32_t> &tri)
{
    geo_mesh *m;
    geo_mesh_create(nullptr, &m);
    geo_mesh_add_vertices(m, (uint32_t)(pos.size() / 3), nullptr);
    std::copy(pos.begin(), pos.end(), m->positions);
    geo_mesh_add_faces(m, tri.data(), (uint32_t)(tri.size() / 3), 3);
    geo_mesh_remove_unreferenced(m, nullptr);
    return m;
}

// ---- the four simplifiers: positions/triangles in, positions/triangles out

using Pos = std::vector<float>;
using Tri = std::vector<uint32_t>;

void run_libgeo(const geo_mesh *src, double ratio, Pos &pos, Tri &tri, double &cpu)
{
    geo_mesh *m;
    geo_mesh_copy(src, &m);
    geo_lod_options o = geo_lod_options_default();
    o.target_ratio = ratio;
    double t0 = geo_cpu_seconds();
    geo_lod_simplify(m, &o, nullptr);
    cpu = geo_cpu_seconds() - t0;
    pos.assign(m->positions, m->positions + (size_t)m->vertex_count * 3);
    tri.assign(m->indices, m->indices + (size_t)m->face_count * 3);
    geo_mesh_destroy(m);
}

void run_meshopt(const geo_mesh *src, double ratio, Pos &pos, Tri &tri, double &cpu)
{
    size_t n = (size_t)src->face_count * 3;
    std::vector<unsigned> out(n);
    size_t target = (size_t)std::llround(ratio * src->face_count) * 3;
    float err = 0;
    double t0 = geo_cpu_seconds();
    size_t k = meshopt_simplify(out.data(), src->indices, n, src->positions, src->vertex_count, 12, target, 1.0f,
                                0, &err);
    cpu = geo_cpu_seconds() - t0;
    pos.assign(src->positions, src->positions + (size_t)src->vertex_count * 3);
    tri.assign(out.begin(), out.begin() + k);
}

void run_cgal(const geo_mesh *src, double ratio, Pos &pos, Tri &tri, double &cpu)
{
    using K = CGAL::Simple_cartesian<double>;
    using SM = CGAL::Surface_mesh<K::Point_3>;
    namespace SMS = CGAL::Surface_mesh_simplification;
    SM sm;
    std::vector<SM::Vertex_index> v(src->vertex_count);
    for (uint32_t i = 0; i < src->vertex_count; i++)
        v[i] = sm.add_vertex(K::Point_3(src->positions[i * 3], src->positions[i * 3 + 1], src->positions[i * 3 + 2]));
    for (uint32_t f = 0; f < src->face_count; f++)
        sm.add_face(v[src->indices[f * 3]], v[src->indices[f * 3 + 1]], v[src->indices[f * 3 + 2]]);
    double t0 = geo_cpu_seconds();
    SMS::Count_ratio_stop_predicate<SM> stop(ratio);
    SMS::GarlandHeckbert_plane_policies<SM, K> policies(sm);
    SMS::edge_collapse(sm, stop, CGAL::parameters::get_cost(policies.get_cost()).get_placement(policies.get_placement()));
    cpu = geo_cpu_seconds() - t0;
    sm.collect_garbage();
    pos.clear();
    tri.clear();
    for (auto vi : sm.vertices()) {
        const auto &p = sm.point(vi);
        pos.push_back((float)p.x()), pos.push_back((float)p.y()), pos.push_back((float)p.z());
    }
    for (auto fi : sm.faces())
        for (auto vi : CGAL::vertices_around_face(sm.halfedge(fi), sm))
            tri.push_back((uint32_t)vi.idx());
}

void run_openmesh(const geo_mesh *src, double ratio, Pos &pos, Tri &tri, double &cpu)
{
    using Mesh = OpenMesh::TriMesh_ArrayKernelT<>;
    Mesh mesh;
    std::vector<Mesh::VertexHandle> v(src->vertex_count);
    for (uint32_t i = 0; i < src->vertex_count; i++)
        v[i] = mesh.add_vertex(Mesh::Point(src->positions[i * 3], src->positions[i * 3 + 1], src->positions[i * 3 + 2]));
    for (uint32_t f = 0; f < src->face_count; f++)
        mesh.add_face(v[src->indices[f * 3]], v[src->indices[f * 3 + 1]], v[src->indices[f * 3 + 2]]);
    double t0 = geo_cpu_seconds();
    // ModNormalFlipping needs face normals and prints a notice when it has
    // to compute them itself: the same work, timed, without the notice.
    mesh.request_face_normals();
    mesh.update_face_normals();
    OpenMesh::Decimater::DecimaterT<Mesh> decimater(mesh);
    OpenMesh::Decimater::ModQuadricT<Mesh>::Handle quadric;
    OpenMesh::Decimater::ModNormalFlippingT<Mesh>::Handle flipping;
    decimater.add(quadric);
    decimater.add(flipping);
    decimater.initialize();
    decimater.decimate_to_faces(0, (size_t)std::llround(ratio * src->face_count));
    mesh.garbage_collection();
    cpu = geo_cpu_seconds() - t0;
    pos.clear();
    tri.clear();
    for (auto vh : mesh.vertices()) {
        const auto &p = mesh.point(vh);
        pos.push_back(p[0]), pos.push_back(p[1]), pos.push_back(p[2]);
    }
    for (auto fh : mesh.faces())
        for (auto vh : mesh.fv_range(fh))
            tri.push_back((uint32_t)vh.idx());
}

struct Result {
    double cpu_median = NAN, rss_mb = NAN;
    uint32_t tris = 0;
    geo_compare_stats q{};
    bool ok = false;
};

// Child: simplify kReps times, write the last result; pipe back the CPU median.
Result measure(const std::string &mesh_path, const geo_mesh *mesh, double ratio, int peer, const std::string &out_path)
{
    Result r;
    int fd[2];
    if (pipe(fd) != 0)
        return r;
    pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        std::vector<double> times;
        Pos pos;
        Tri tri;
        for (int rep = 0; rep < kReps; rep++) {
            double cpu = 0;
            switch (peer) {
            case 0: run_libgeo(mesh, ratio, pos, tri, cpu); break;
            case 1: run_meshopt(mesh, ratio, pos, tri, cpu); break;
            case 2: run_cgal(mesh, ratio, pos, tri, cpu); break;
            default: run_openmesh(mesh, ratio, pos, tri, cpu); break;
            }
            times.push_back(cpu);
        }
        geo_mesh *m = make_mesh(pos, tri);
        geo_status s = geo_mesh_write(out_path.c_str(), m, nullptr);
        double med = bench_median(times.data(), times.size());
        uint32_t tris = m->face_count;
        geo_mesh_destroy(m);
        double msg[2] = {s == GEO_OK ? med : -1.0, (double)tris};
        if (write(fd[1], msg, sizeof msg) != (ssize_t)sizeof msg)
            _exit(1);
        _exit(0);
    }
    close(fd[1]);
    double msg[2] = {-1, 0};
    ssize_t got = read(fd[0], msg, sizeof msg);
    close(fd[0]);
    int status;
    struct rusage u;
    wait4(pid, &status, 0, &u);
    if (got != (ssize_t)sizeof msg || msg[0] < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return r;
    r.cpu_median = msg[0];
    r.tris = (uint32_t)msg[1];
    r.rss_mb = u.ru_maxrss / 1024.0;
    geo_mesh *res;
    if (geo_mesh_read(out_path.c_str(), nullptr, &res, nullptr) != GEO_OK)
        return r;
    geo_compare_options co = geo_compare_options_default();
    co.samples = 1000000;
    r.ok = geo_mesh_compare(mesh, res, &co, &r.q) == GEO_OK;
    geo_mesh_destroy(res);
    (void)mesh_path;
    return r;
}

bool extract_cgal_meshes(const std::string &dir)
{
    std::string probe = dir + "/data/meshes/elephant.off";
    if (access(probe.c_str(), R_OK) == 0)
        return true;
    std::string cmd = "tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C '" + dir +
                      "' data/meshes/elephant.off data/meshes/fandisk.off data/meshes/camel.off "
                      "data/meshes/armadillo.off data/meshes/bunny00.off 2>/dev/null";
    return system(cmd.c_str()) == 0 && access(probe.c_str(), R_OK) == 0;
}

} // namespace

int main(int argc, char **argv)
{
    std::string cache = bench_cache_dir();
    if (!extract_cgal_meshes(cache)) {
        printf("bench lod: skipped: CGAL's data set (libcgal-demo) is not installed\n");
        return 0;
    }
    std::vector<std::string> names = {"elephant", "fandisk", "camel", "armadillo", "bunny00", "bunny00-loop2"};
    if (argc > 1)
        names.assign(argv + 1, argv + argc);
    const double ratios[] = {0.5, 0.1, 0.01};
    // GEO_BENCH_LOD_PEERS=libgeo,meshopt narrows the run (libgeo always runs: it is the base).
    const char *only = getenv("GEO_BENCH_LOD_PEERS");
    printf("libgeo simplify vs meshoptimizer %d.%d, CGAL GH plane, OpenMesh Decimater (quadric + normal flipping)\n",
           MESHOPTIMIZER_VERSION / 1000, MESHOPTIMIZER_VERSION % 1000 / 10);
    printf("CPU = median user+sys of %d runs of the simplification alone; RSS = peak of the child process;\n"
           "quality by geo compare (1e6 samples per surface): Hausdorff and RMS / bbox diagonal, flipped faces.\n\n",
           kReps);
    printf("%-14s %5s %-9s %9s %8s %8s %7s %9s %9s %5s %4s\n", "mesh", "ratio", "library", "tris", "CPU ms",
           "x libgeo", "RSS MB", "hausdorff", "rms", "flips", "mfd");
    for (const std::string &name : names) {
        geo_mesh *mesh = nullptr;
        std::string path = cache + "/data/meshes/" + name + ".off";
        if (name == "bunny00-loop2") {
            std::string big = cache + "/bunny00-loop2.off";
            if (access(big.c_str(), R_OK) != 0) {
                geo_mesh *base;
                if (geo_mesh_read((cache + "/data/meshes/bunny00.off").c_str(), nullptr, &base, nullptr))
                    continue;
                geo_subdivide_options so = geo_subdivide_options_default();
                so.scheme = GEO_SUBDIVISION_LOOP;
                so.level = 2;
                geo_mesh *fine;
                if (geo_mesh_subdivide(base, &so, &fine, nullptr) != GEO_OK) {
                    geo_mesh_destroy(base);
                    continue;
                }
                geo_mesh_drop_attributes(fine, GEO_ATTR_NORMAL | GEO_ATTR_UV | GEO_ATTR_COLOR);
                geo_mesh_write(big.c_str(), fine, nullptr);
                geo_mesh_destroy(base);
                geo_mesh_destroy(fine);
            }
            path = big;
        }
        if (geo_mesh_read(path.c_str(), nullptr, &mesh, nullptr) != GEO_OK) {
            printf("%-14s: cannot read %s: %s\n", name.c_str(), path.c_str(), geo_last_error());
            continue;
        }
        geo_mesh_triangulate_fan(mesh);
        for (double ratio : ratios) {
            double base_cpu = NAN;
            for (int peer = 0; peer < 4; peer++) {
                if (only && peer > 0 && !strstr(only, kPeers[peer]))
                    continue;
                std::string out = cache + "/lod-" + name + "-" + kPeers[peer] + ".off";
                Result r = measure(path, mesh, ratio, peer, out);
                if (!r.ok) {
                    printf("%-14s %5.2f %-9s failed\n", name.c_str(), ratio, kPeers[peer]);
                    continue;
                }
                if (peer == 0)
                    base_cpu = r.cpu_median;
                printf("%-14s %5.2f %-9s %9u %8.1f %8.2f %7.1f %9.6f %9.7f %5u %4s\n", name.c_str(), ratio,
                       kPeers[peer], r.tris, r.cpu_median * 1e3, r.cpu_median / base_cpu, r.rss_mb,
                       r.q.hausdorff_rel, r.q.rms_rel, r.q.flips, r.q.manifold_b ? "yes" : "no");
                fflush(stdout);
            }
        }
        geo_mesh_destroy(mesh);
    }
    return 0;
}
