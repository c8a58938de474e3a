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
//
// A second table, on textured assets (`bench_lod textured [INPUT...]`, or
// GEO_BENCH_LOD_TABLE=textured under bench/run), puts libgeo beside gltfpack
// (meshoptimizer's glTF pipeline, run as a program) and meshopt_simplify on
// meshes whose uv (and normal) seams split vertices: what a simplifier does
// to the seams shows in the result welded by position (cracks: new boundary
// or non-manifold edges) and in the uv stretch.

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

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
#include "geo/uv.h"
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

// Runs body in a forked child, which pipes back two figures: body's result
// (the CPU median of its runs, < 0 when it failed) and one it stores in
// *extra. The parent receives them in msg and the child's resource use in
// *usage; false when the child failed.
template <typename Body> bool run_in_child(Body body, double msg[2], struct rusage *usage)
{
    int fd[2];
    if (pipe(fd) != 0)
        return false;
    pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        double out[2] = {-1, 0};
        out[0] = body(&out[1]);
        if (write(fd[1], out, sizeof out) != (ssize_t)sizeof out)
            _exit(1);
        _exit(0);
    }
    close(fd[1]);
    msg[0] = -1, msg[1] = 0;
    ssize_t got = read(fd[0], msg, 2 * sizeof *msg);
    close(fd[0]);
    int status;
    wait4(pid, &status, 0, usage);
    return got == (ssize_t)(2 * sizeof *msg) && msg[0] >= 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// Child: simplify kReps times, write the last result; pipe back the CPU median.
Result measure(const std::string &mesh_path, const geo_mesh *mesh, double ratio, int peer, const std::string &out_path)
{
    Result r;
    double msg[2];
    struct rusage u;
    bool ran = run_in_child(
        [&](double *tris) {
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
            *tris = m->face_count;
            geo_mesh_destroy(m);
            return s == GEO_OK ? med : -1.0;
        },
        msg, &u);
    if (!ran)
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

// ---- the textured table ---------------------------------------------------

const char *const kTexPeers[] = {"libgeo", "libgeo-aw", "meshopt", "gltfpack"};
enum { TEX_LIBGEO, TEX_LIBGEO_AW, TEX_MESHOPT, TEX_GLTFPACK, TEX_PEERS };
// The CLI's --attribute-weights uv=1,normal=0.1 (uv, normal, colour).
const float kTexWeights[3] = {1.0f, 0.1f, 0.0f};
// Inputs this small say nothing at 1%.
const uint32_t kTexMinTriangles = 500;

struct TexInput {
    std::string name, origin;
    geo_mesh *mesh = nullptr;
};

// A copy of src's vertices (every attribute) with these triangles, unreferenced vertices dropped.
geo_mesh *with_triangles(const geo_mesh *src, const uint32_t *tri, size_t count)
{
    geo_mesh *m;
    if (geo_mesh_create(nullptr, &m) != GEO_OK)
        return nullptr;
    geo_mesh_enable_attributes(m, geo_mesh_attributes(src));
    geo_mesh_add_vertices(m, src->vertex_count, nullptr);
    size_t n = src->vertex_count;
    std::copy(src->positions, src->positions + n * 3, m->positions);
    if (src->normals)
        std::copy(src->normals, src->normals + n * 3, m->normals);
    if (src->uvs)
        std::copy(src->uvs, src->uvs + n * 2, m->uvs);
    if (src->colors)
        std::copy(src->colors, src->colors + n * 4, m->colors);
    geo_mesh_add_faces(m, tri, (uint32_t)count, 3);
    geo_mesh_remove_unreferenced(m, nullptr);
    return m;
}

// A triangle mesh through assimp (glTF inputs, and gltfpack's output): the
// scene's meshes with their node transforms applied, one after the other;
// lines and points are left out. Null when the file does not load.
geo_mesh *read_assimp(const std::string &path, bool *all_uvs)
{
    Assimp::Importer importer;
    const aiScene *scene =
        importer.ReadFile(path, aiProcess_Triangulate | aiProcess_PreTransformVertices | aiProcess_JoinIdenticalVertices);
    if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE))
        return nullptr;
    bool uvs = true, normals = true, any = false;
    for (unsigned i = 0; i < scene->mNumMeshes; i++) {
        const aiMesh *am = scene->mMeshes[i];
        if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE))
            continue;
        any = true;
        uvs &= am->HasTextureCoords(0);
        normals &= am->HasNormals();
    }
    *all_uvs = any && uvs;
    geo_mesh *m;
    if (!any || geo_mesh_create(nullptr, &m) != GEO_OK)
        return nullptr;
    geo_mesh_enable_attributes(m, (uvs ? (unsigned)GEO_ATTR_UV : 0u) | (normals ? (unsigned)GEO_ATTR_NORMAL : 0u));
    std::vector<uint32_t> tri;
    for (unsigned i = 0; i < scene->mNumMeshes; i++) {
        const aiMesh *am = scene->mMeshes[i];
        if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE))
            continue;
        uint32_t base;
        geo_mesh_add_vertices(m, am->mNumVertices, &base);
        for (unsigned v = 0; v < am->mNumVertices; v++) {
            size_t k = (size_t)base + v;
            const aiVector3D &p = am->mVertices[v];
            m->positions[k * 3] = p.x, m->positions[k * 3 + 1] = p.y, m->positions[k * 3 + 2] = p.z;
            if (uvs)
                m->uvs[k * 2] = am->mTextureCoords[0][v].x, m->uvs[k * 2 + 1] = am->mTextureCoords[0][v].y;
            if (normals) {
                const aiVector3D &n = am->mNormals[v];
                m->normals[k * 3] = n.x, m->normals[k * 3 + 1] = n.y, m->normals[k * 3 + 2] = n.z;
            }
        }
        tri.clear();
        for (unsigned f = 0; f < am->mNumFaces; f++)
            if (am->mFaces[f].mNumIndices == 3)
                for (int c = 0; c < 3; c++)
                    tri.push_back(base + am->mFaces[f].mIndices[c]);
        geo_mesh_add_faces(m, tri.data(), (uint32_t)(tri.size() / 3), 3);
    }
    geo_mesh_remove_unreferenced(m, nullptr);
    return m;
}

// The seam figures of a mesh: its edges after welding by position (boundary
// and non-manifold: a simplifier that tears a seam open adds boundary
// edges), whether the welded mesh is manifold, and the seam edges: edges
// used by one face in index space whose welded edge has two faces or more.
struct SeamReport {
    uint64_t boundary = 0, nonmanifold = 0, seam = 0;
    bool manifold = false, ok = false;
};

uint64_t edge_key(uint32_t a, uint32_t b)
{
    return a < b ? (uint64_t)a << 32 | b : (uint64_t)b << 32 | a;
}

SeamReport seam_report(const geo_mesh *m)
{
    SeamReport r;
    geo_mesh *w;
    if (geo_mesh_copy(m, &w) != GEO_OK)
        return r;
    std::vector<uint32_t> remap(m->vertex_count);
    geo_weld_options wo = geo_weld_options_default();
    wo.positions_only = true;
    geo_mesh_report rep;
    if (geo_mesh_weld(w, &wo, remap.data(), nullptr) == GEO_OK && geo_mesh_validate(w, &rep) == GEO_OK) {
        r.boundary = rep.boundary_edges;
        r.nonmanifold = rep.nonmanifold_edges;
        r.manifold = rep.manifold;
        r.ok = true;
    }
    geo_mesh_destroy(w);
    std::unordered_map<uint64_t, uint32_t> index_uses, welded_uses;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t n = geo_mesh_face_size(m, f);
        for (uint32_t i = 0; i < n; i++) {
            uint32_t a = c[i], b = c[(i + 1) % n];
            index_uses[edge_key(a, b)]++;
            if (remap[a] != remap[b])
                welded_uses[edge_key(remap[a], remap[b])]++;
        }
    }
    for (const auto &e : index_uses) {
        if (e.second != 1)
            continue;
        uint32_t a = (uint32_t)(e.first >> 32), b = (uint32_t)e.first;
        auto it = welded_uses.find(edge_key(remap[a], remap[b]));
        r.seam += it != welded_uses.end() && it->second >= 2;
    }
    return r;
}

// The .uv beside armadillo_seam.off: one "u v" line per OFF vertex.
bool read_uv_file(const std::string &path, geo_mesh *m)
{
    FILE *f = fopen(path.c_str(), "r");
    if (!f)
        return false;
    geo_mesh_enable_attributes(m, GEO_ATTR_UV);
    uint32_t n = 0;
    float u, v;
    while (n < m->vertex_count && fscanf(f, "%f %f", &u, &v) == 2)
        m->uvs[(size_t)n * 2] = u, m->uvs[(size_t)n * 2 + 1] = v, n++;
    fclose(f);
    return n == m->vertex_count;
}

// Whether the mesh's uvs are a map at all (one shared vt is not).
bool has_real_uvs(const geo_mesh *m)
{
    if (!m->uvs)
        return false;
    std::set<std::pair<float, float>> seen;
    for (uint32_t v = 0; v < m->vertex_count && seen.size() < 3; v++)
        seen.insert({m->uvs[(size_t)v * 2], m->uvs[(size_t)v * 2 + 1]});
    return seen.size() >= 3;
}

bool prepare(geo_mesh *m)
{
    return geo_mesh_triangulate_fan(m) == GEO_OK && geo_mesh_remove_unreferenced(m, nullptr) == GEO_OK &&
           geo_mesh_triangle_count(m) >= kTexMinTriangles;
}

// Every textured input, in table order: Spot, the spider, the armadillo with
// its seam, CGAL's meshes under libgeo's cylindrical and spherical maps, then
// the other textured OBJ and glTF models of assimp-testmodels.
std::vector<TexInput> textured_inputs(const std::string &cache, const char *shared)
{
    std::vector<TexInput> in;
    std::set<std::string> taken;
    auto add = [&](const std::string &name, const std::string &origin, geo_mesh *m) {
        if (m && prepare(m) && has_real_uvs(m)) {
            in.push_back({name, origin, m});
            taken.insert(origin);
        } else {
            geo_mesh_destroy(m);
        }
    };
    auto read = [](const std::string &path) {
        geo_mesh *m = nullptr;
        return geo_mesh_read(path.c_str(), nullptr, &m, nullptr) == GEO_OK ? m : nullptr;
    };
    std::string data = shared ? shared : "";
    add("spot", data + "/models/spot/spot_triangulated.obj", read(data + "/models/spot/spot_triangulated.obj"));
    add("spider", "/usr/share/assimp/models/OBJ/spider.obj", read("/usr/share/assimp/models/OBJ/spider.obj"));
    std::string seam = data + "/lod/armadillo_seam.off";
    geo_mesh *arm = read(seam);
    if (arm && !read_uv_file(seam + ".uv", arm)) {
        geo_mesh_destroy(arm);
        arm = nullptr;
    }
    add("armadillo_seam", seam, arm);
    for (const char *name : {"bunny00", "camel", "elephant", "armadillo", "fandisk"}) {
        std::string path = cache + "/data/meshes/" + name + ".off";
        for (geo_uv_map map : {GEO_UV_CYLINDRICAL, GEO_UV_SPHERICAL}) {
            geo_mesh *m = read(path);
            geo_uv_options uo = geo_uv_options_default();
            uo.map = map;
            if (m && geo_mesh_generate_uvs(m, &uo, nullptr) != GEO_OK) {
                geo_mesh_destroy(m);
                m = nullptr;
            }
            add(std::string(name) + (map == GEO_UV_CYLINDRICAL ? "-cyl" : "-sph"), path + " " + geo_uv_map_name(map),
                m);
        }
    }
    // assimp-testmodels: textured OBJ (libgeo's reader) and glTF (assimp), one of each model name.
    namespace fs = std::filesystem;
    std::vector<std::string> files;
    std::error_code ec;
    for (const char *dir : {"/usr/share/assimp/models/OBJ", "/usr/share/assimp/models/glTF",
                            "/usr/share/assimp/models/glTF2"})
        for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
             it.increment(ec)) {
            std::string ext = it->path().extension().string();
            if (ext == ".obj" || ext == ".gltf" || ext == ".glb")
                files.push_back(it->path().string());
        }
    std::sort(files.begin(), files.end());
    std::set<std::string> stems;
    for (const std::string &path : files) {
        std::string stem = fs::path(path).stem().string();
        if (taken.count(path) || stems.count(stem))
            continue;
        geo_mesh *m = nullptr;
        bool uvs = false;
        if (fs::path(path).extension() == ".obj") {
            m = read(path);
            uvs = m && m->uvs;
        } else {
            m = read_assimp(path, &uvs);
        }
        if (!m || !uvs) {
            geo_mesh_destroy(m);
            continue;
        }
        size_t before = in.size();
        add(stem, path, m);
        if (in.size() > before)
            stems.insert(stem);
    }
    return in;
}

struct TexResult {
    bool ok = false;
    double cpu = NAN;  // median of the simplification alone (not separable in gltfpack)
    double proc = NAN; // median of the whole process: geo simplify or gltfpack, OBJ in, result out
    uint32_t tris = 0;
    geo_compare_stats q{};
    geo_uv_stats uv{};
    SeamReport seams;
};

void tex_measure_result(const geo_mesh *input, const geo_mesh *res, TexResult &r)
{
    r.tris = (uint32_t)geo_mesh_triangle_count(res);
    geo_compare_options co = geo_compare_options_default();
    co.samples = 1000000;
    r.ok = geo_mesh_compare(input, res, &co, &r.q) == GEO_OK;
    if (geo_uv_measure(res, &r.uv) != GEO_OK)
        r.uv.stretch_l2 = NAN;
    r.seams = seam_report(res);
}

// libgeo (two option sets) and meshopt_simplify in a forked child, kReps
// times; the last result written as OBJ (uvs and normals kept) and read back.
TexResult tex_measure_library(const geo_mesh *mesh, double ratio, int peer, const std::string &out_path)
{
    TexResult r;
    double msg[2];
    struct rusage u;
    bool ran = run_in_child(
        [&](double *) {
            std::vector<double> times;
            geo_mesh *res = nullptr;
            for (int rep = 0; rep < kReps; rep++) {
                geo_mesh_destroy(res);
                res = nullptr;
                double t0 = 0, cpu = -1;
                if (peer == TEX_MESHOPT) {
                    size_t n = (size_t)mesh->face_count * 3;
                    std::vector<unsigned> out(n);
                    size_t target = (size_t)std::llround(ratio * mesh->face_count) * 3;
                    float err = 0;
                    t0 = geo_cpu_seconds();
                    size_t k = meshopt_simplify(out.data(), mesh->indices, n, mesh->positions, mesh->vertex_count, 12,
                                                target, 1.0f, 0, &err);
                    cpu = geo_cpu_seconds() - t0;
                    res = with_triangles(mesh, out.data(), k / 3);
                } else {
                    geo_mesh_copy(mesh, &res);
                    geo_lod_options o = geo_lod_options_default();
                    o.target_ratio = ratio;
                    if (peer == TEX_LIBGEO_AW)
                        std::copy(kTexWeights, kTexWeights + 3, o.attribute_weights);
                    t0 = geo_cpu_seconds();
                    geo_status s = geo_lod_simplify(res, &o, nullptr);
                    cpu = s == GEO_OK ? geo_cpu_seconds() - t0 : -1;
                }
                if (cpu < 0 || !res)
                    _exit(1);
                times.push_back(cpu);
            }
            geo_status s = geo_mesh_write(out_path.c_str(), res, nullptr);
            geo_mesh_destroy(res);
            return s == GEO_OK ? bench_median(times.data(), times.size()) : -1.0;
        },
        msg, &u);
    if (!ran)
        return r;
    geo_mesh *res;
    if (geo_mesh_read(out_path.c_str(), nullptr, &res, nullptr) != GEO_OK)
        return r;
    tex_measure_result(mesh, res, r);
    r.cpu = msg[0];
    geo_mesh_destroy(res);
    return r;
}

// One run of a program (its output to /dev/null): user+sys CPU of the process, or -1 when it failed.
double run_program(const std::vector<std::string> &args)
{
    std::vector<char *> argv;
    for (const std::string &a : args)
        argv.push_back(const_cast<char *>(a.c_str()));
    argv.push_back(nullptr);
    pid_t pid = fork();
    if (pid == 0) {
        int null = open("/dev/null", O_WRONLY);
        if (null >= 0) {
            dup2(null, 1);
            dup2(null, 2);
        }
        execvp(argv[0], argv.data());
        _exit(127);
    }
    if (pid < 0)
        return -1;
    int status;
    struct rusage u;
    if (wait4(pid, &status, 0, &u) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return -1;
    return (double)u.ru_utime.tv_sec + u.ru_utime.tv_usec * 1e-6 + (double)u.ru_stime.tv_sec +
           u.ru_stime.tv_usec * 1e-6;
}

// Median CPU of kReps runs of a program; -1 when one failed.
double program_median(const std::vector<std::string> &args)
{
    std::vector<double> times;
    for (int rep = 0; rep < kReps; rep++) {
        double t = run_program(args);
        if (t < 0)
            return -1;
        times.push_back(t);
    }
    return bench_median(times.data(), times.size());
}

std::string read_text(const std::string &path)
{
    std::string text;
    FILE *f = fopen(path.c_str(), "rb");
    if (!f)
        return text;
    char buf[65536];
    for (size_t n; (n = fread(buf, 1, sizeof buf, f)) > 0;)
        text.append(buf, n);
    fclose(f);
    return text;
}

bool write_text(const std::string &path, const std::string &text)
{
    FILE *f = fopen(path.c_str(), "wb");
    if (!f)
        return false;
    bool ok = fwrite(text.data(), 1, text.size(), f) == text.size();
    return fclose(f) == 0 && ok;
}

// The input as gltfpack reads it: OBJ with every material textured by
// `texture`. gltfpack keeps uvs only for textured materials, and a map it
// cannot read becomes a glTF image without a source that assimp refuses, so
// every map (the spider's Windows paths, regr01's none) names one that is there.
bool write_gltfpack_input(const geo_mesh *mesh, const std::string &obj, const std::string &texture)
{
    if (geo_mesh_write(obj.c_str(), mesh, nullptr) != GEO_OK)
        return false;
    std::string mtl = obj.substr(0, obj.rfind('.')) + ".mtl", map = "map_Kd " + texture + "\n";
    if (!mesh->material_count) {
        std::string name = mtl.substr(mtl.rfind('/') + 1);
        return write_text(mtl, "newmtl textured\n" + map) &&
               write_text(obj, "mtllib " + name + "\nusemtl textured\n" + read_text(obj));
    }
    std::string in = read_text(mtl), out;
    for (size_t at = 0; at < in.size();) {
        size_t end = in.find('\n', at);
        end = end == std::string::npos ? in.size() : end + 1;
        std::string line = in.substr(at, end - at);
        at = end;
        if (line.compare(0, 4, "map_") == 0 || line.compare(0, 4, "bump") == 0)
            continue;
        out += line;
        if (line.compare(0, 7, "newmtl ") == 0)
            out += map;
    }
    return write_text(mtl, out);
}

bool gltfpack_available()
{
    return system("gltfpack -v >/dev/null 2>&1") == 0;
}

void textured_table(const std::string &cache, const std::vector<std::string> &only_names)
{
    const char *shared = getenv("GEO_SHARED_DATA");
    if (!shared)
        shared = "/work/shared/data";
    std::vector<TexInput> inputs = textured_inputs(cache, shared);
    // Spot's atlas, beside the files gltfpack reads (it looks for a map
    // there, whatever its path), as the texture of every input.
    std::string texture = "lodtex-texture.png";
    write_text(cache + "/" + texture, read_text(std::string(shared) + "/models/spot/spot_texture.png"));
    const char *only = getenv("GEO_BENCH_LOD_PEERS");
    bool have_gltfpack = gltfpack_available();
    printf("textured assets: libgeo simplify (CLI defaults; -aw: --attribute-weights uv=1,normal=0.1) vs gltfpack "
           "-si R -noq%s and meshopt_simplify %d.%d\n",
           have_gltfpack ? "" : " (not installed: scripts/setup)", MESHOPTIMIZER_VERSION / 1000,
           MESHOPTIMIZER_VERSION % 1000 / 10);
    printf("CPU = median user+sys of %d runs of the simplification alone (nan: not separable); proc = median\n"
           "user+sys of the whole program on the same OBJ (geo simplify, OBJ out; gltfpack, glb out, read back through\n"
           "assimp), x gltfpk = proc / gltfpack's proc. Quality by geo compare (1e6 samples): Hausdorff and RMS / bbox diagonal, flips = faces facing against the input; stretch = L2\n"
           "texture stretch (Sander 2001, 1 = isometric up to scale), uvflip = triangles with reversed uv winding.\n"
           "Welded by position: mfd = manifold, wbnd/wnm = boundary/non-manifold edges (more than the input's:\n"
           "seam cracks); seam = edges open in index space but closed after welding.\n\n",
           kReps);
    printf("%-16s %5s %-9s %7s %8s %8s %8s %9s %9s %9s %5s %6s %4s %5s %4s %5s\n", "mesh", "ratio", "library",
           "tris", "CPU ms", "proc ms", "x gltfpk", "hausdorff", "rms", "stretch", "flips", "uvflip", "mfd", "wbnd", "wnm", "seam");
    const double ratios[] = {0.5, 0.1, 0.01};
    for (TexInput &in : inputs) {
        if (!only_names.empty() && std::find(only_names.begin(), only_names.end(), in.name) == only_names.end()) {
            geo_mesh_destroy(in.mesh);
            continue;
        }
        geo_uv_stats uv0{};
        geo_uv_measure(in.mesh, &uv0);
        SeamReport s0 = seam_report(in.mesh);
        std::string obj = cache + "/lodtex-" + in.name + ".obj", glb = cache + "/lodtex-" + in.name + ".glb";
        bool cli = write_gltfpack_input(in.mesh, obj, texture);
        bool gp = have_gltfpack && (!only || strstr(only, "gltfpack")) && cli;
        printf("%-16s %5s %-9s %7llu %8s %8s %8s %9s %9s %9.4g %5s %6u %4s %5llu %4llu %5llu   %s\n", in.name.c_str(), "-",
               "input", (unsigned long long)geo_mesh_triangle_count(in.mesh), "-", "-", "-", "-", "-", uv0.stretch_l2, "-",
               uv0.flipped_faces, s0.manifold ? "yes" : "no", (unsigned long long)s0.boundary,
               (unsigned long long)s0.nonmanifold, (unsigned long long)s0.seam, in.origin.c_str());
        fflush(stdout);
        for (double ratio : ratios) {
            TexResult res[TEX_PEERS];
            char ratio_text[32];
            snprintf(ratio_text, sizeof ratio_text, "%g", ratio);
            for (int peer = 0; peer < TEX_PEERS; peer++) {
                if (peer == TEX_GLTFPACK) {
                    if (!gp)
                        continue;
                    double t = program_median({"gltfpack", "-i", obj, "-o", glb, "-si", ratio_text, "-noq"});
                    bool uvs = false;
                    geo_mesh *out = t >= 0 ? read_assimp(glb, &uvs) : nullptr;
                    if (out) {
                        tex_measure_result(in.mesh, out, res[peer]);
                        res[peer].proc = t;
                    }
                    geo_mesh_destroy(out);
                } else {
                    if (only && peer > TEX_LIBGEO && !strstr(only, kTexPeers[peer]))
                        continue;
                    std::string out = cache + "/lodtex-" + in.name + "-" + kTexPeers[peer] + ".obj";
                    res[peer] = tex_measure_library(in.mesh, ratio, peer, out);
                    if (peer != TEX_MESHOPT && cli && res[peer].ok) {
                        std::vector<std::string> args = {GEO_CLI_PATH, "simplify", obj, "-o", cache + "/lodtex-cli.obj",
                                                         "--ratio", ratio_text, "-q"};
                        if (peer == TEX_LIBGEO_AW)
                            args.insert(args.end(), {"--attribute-weights", "uv=1,normal=0.1"});
                        double t = program_median(args);
                        res[peer].proc = t >= 0 ? t : NAN;
                    }
                }
            }
            for (int peer = 0; peer < TEX_PEERS; peer++) {
                const TexResult &r = res[peer];
                bool ran = peer != TEX_GLTFPACK ? !only || peer == TEX_LIBGEO || strstr(only, kTexPeers[peer]) : gp;
                if (!ran)
                    continue;
                if (!r.ok) {
                    printf("%-16s %5.2f %-9s failed\n", in.name.c_str(), ratio, kTexPeers[peer]);
                    continue;
                }
                double x = res[TEX_GLTFPACK].ok ? r.proc / res[TEX_GLTFPACK].proc : NAN;
                printf("%-16s %5.2f %-9s %7u %8.2f %8.2f %8.2f %9.6f %9.7f %9.4g %5u %6u %4s %5llu %4llu %5llu\n",
                       in.name.c_str(), ratio, kTexPeers[peer], r.tris, r.cpu * 1e3, r.proc * 1e3, x, r.q.hausdorff_rel, r.q.rms_rel,
                       r.uv.stretch_l2, r.q.flips, r.uv.flipped_faces, r.seams.manifold ? "yes" : "no",
                       (unsigned long long)r.seams.boundary, (unsigned long long)r.seams.nonmanifold,
                       (unsigned long long)r.seams.seam);
            }
            fflush(stdout);
        }
        geo_mesh_destroy(in.mesh);
    }
}

} // namespace

int main(int argc, char **argv)
{
    std::string cache = bench_cache_dir();
    if (!extract_cgal_meshes(cache)) {
        printf("bench lod: skipped: CGAL's data set (libcgal-demo) is not installed\n");
        return 0;
    }
    // `bench_lod textured [INPUT...]` or GEO_BENCH_LOD_TABLE=textured runs the
    // textured table alone, GEO_BENCH_LOD_TABLE=cgal (or mesh names) CGAL's.
    const char *table = getenv("GEO_BENCH_LOD_TABLE");
    if (table && strcmp(table, "textured") != 0 && strcmp(table, "cgal") != 0) {
        fprintf(stderr, "bench lod: GEO_BENCH_LOD_TABLE: expected cgal or textured, got '%s'\n", table);
        return 2;
    }
    if ((argc > 1 && strcmp(argv[1], "textured") == 0) || (table && strcmp(table, "textured") == 0)) {
        int first = argc > 1 && strcmp(argv[1], "textured") == 0 ? 2 : 1;
        textured_table(cache, std::vector<std::string>(argv + std::min(first, argc), argv + argc));
        return 0;
    }
    bool with_textured = argc == 1 && !table;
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
    if (with_textured) {
        printf("\n");
        textured_table(cache, {});
    }
    return 0;
}
