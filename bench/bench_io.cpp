// bench_io: OBJ reading and writing, libgeo against tinyobjloader and assimp,
// plus `geo convert big.obj big.ply` end to end.
//
// The input is a ~3.3M-triangle v/vt/vn OBJ generated once into the cache
// dir: the Armadillo from the shared data (a torus grid when that is absent),
// midpoint-subdivided, with area-weighted normals and a spherical UV map whose
// seam gives the file distinct vt and v indices, as scanned-and-textured
// models have.
//
// Every measurement runs in its own forked child so that peak RSS
// (ru_maxrss) belongs to one loader only; the parent never holds a mesh, so
// the RSS a child inherits at fork is a few MB. CPU time is user+sys of the
// measured call; medians of several runs are reported, and ratios are taken
// against tinyobjloader measured in the same run because the machine is
// shared and absolute times are noisy.

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <tiny_obj_loader.h>

extern "C" {
#include "benchutil.h"
#include "geo/io.h"
#include "geo/mesh.h"
}

namespace {

// Bump when the generator changes so stale cached inputs are regenerated.
const char *const kInputName = "io-big-v1.obj";
const unsigned kChildTimeoutSeconds = 600;

struct InputMeta {
    uint64_t positions = 0, texcoords = 0, normals = 0, faces = 0, welded = 0, bytes = 0;
};

// ---------------------------------------------------------------- generator

struct Surface {
    std::vector<float> pos;     // xyz
    std::vector<uint32_t> tri;  // 3 per triangle
};

bool load_base_model(const std::string &path, Surface &s)
{
    tinyobj::ObjReader reader;
    tinyobj::ObjReaderConfig config;
    config.vertex_color = false;
    if (!reader.ParseFromFile(path, config))
        return false;
    const auto &v = reader.GetAttrib().vertices;
    s.pos.assign(v.begin(), v.end());
    for (const auto &shape : reader.GetShapes())
        for (const auto &idx : shape.mesh.indices)
            s.tri.push_back(static_cast<uint32_t>(idx.vertex_index));
    return !s.tri.empty() && s.tri.size() % 3 == 0;
}

// Fallback when no model is available: a bumpy torus grid of 2*U*V triangles.
void make_torus(Surface &s, uint32_t U, uint32_t V)
{
    for (uint32_t i = 0; i < U; i++)
        for (uint32_t j = 0; j < V; j++) {
            double a = 2 * M_PI * i / U, b = 2 * M_PI * j / V;
            double r = 1.0 + 0.02 * std::sin(13 * a) * std::cos(7 * b);
            s.pos.push_back(static_cast<float>((3 + r * std::cos(b)) * std::cos(a)));
            s.pos.push_back(static_cast<float>(r * std::sin(b)));
            s.pos.push_back(static_cast<float>((3 + r * std::cos(b)) * std::sin(a)));
        }
    for (uint32_t i = 0; i < U; i++)
        for (uint32_t j = 0; j < V; j++) {
            uint32_t a = i * V + j, b = ((i + 1) % U) * V + j;
            uint32_t c = ((i + 1) % U) * V + (j + 1) % V, d = i * V + (j + 1) % V;
            s.tri.insert(s.tri.end(), {a, b, c, a, c, d});
        }
}

// One 1-to-4 midpoint subdivision step.
void subdivide(Surface &s)
{
    std::unordered_map<uint64_t, uint32_t> mid;
    mid.reserve(s.tri.size() * 2);
    auto midpoint = [&](uint32_t a, uint32_t b) {
        uint64_t key = (uint64_t)std::min(a, b) << 32 | std::max(a, b);
        auto it = mid.find(key);
        if (it != mid.end())
            return it->second;
        uint32_t m = static_cast<uint32_t>(s.pos.size() / 3);
        for (int k = 0; k < 3; k++)
            s.pos.push_back(0.5f * (s.pos[3 * a + k] + s.pos[3 * b + k]));
        mid.emplace(key, m);
        return m;
    };
    std::vector<uint32_t> out;
    out.reserve(s.tri.size() * 4);
    for (size_t t = 0; t < s.tri.size(); t += 3) {
        uint32_t a = s.tri[t], b = s.tri[t + 1], c = s.tri[t + 2];
        uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
        out.insert(out.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
    }
    s.tri.swap(out);
}

struct TextBuffer {
    FILE *f;
    std::vector<char> buf = std::vector<char>(1 << 20);
    size_t n = 0;
    bool ok = true;
    explicit TextBuffer(FILE *file) : f(file) {}
    void reserve(size_t k)
    {
        if (n + k > buf.size())
            flush();
    }
    void flush()
    {
        if (n && fwrite(buf.data(), 1, n, f) != n)
            ok = false;
        n = 0;
    }
    void put(const char *s)
    {
        size_t k = strlen(s);
        reserve(k);
        memcpy(buf.data() + n, s, k);
        n += k;
    }
    void real(float v, int precision)
    {
        reserve(32);
        buf[n++] = ' ';
        auto r = std::to_chars(buf.data() + n, buf.data() + buf.size(), v, std::chars_format::general, precision);
        n = static_cast<size_t>(r.ptr - buf.data());
    }
    void index(uint32_t v)
    {
        reserve(16);
        auto r = std::to_chars(buf.data() + n, buf.data() + buf.size(), v);
        n = static_cast<size_t>(r.ptr - buf.data());
    }
    void ch(char c)
    {
        reserve(1);
        buf[n++] = c;
    }
};

std::string meta_path(const std::string &input) { return input + ".meta"; }

bool read_meta(const std::string &input, InputMeta &m)
{
    FILE *f = fopen(meta_path(input).c_str(), "r");
    if (!f)
        return false;
    unsigned long long p, t, n, fc, w, b;
    int got = fscanf(f, "%llu %llu %llu %llu %llu %llu", &p, &t, &n, &fc, &w, &b);
    fclose(f);
    if (got != 6)
        return false;
    m = InputMeta{p, t, n, fc, w, b};
    struct stat st;
    return stat(input.c_str(), &st) == 0 && (uint64_t)st.st_size == m.bytes;
}

// Writes the big OBJ (temp file + rename, so an interrupted run leaves no
// half-written input) and its .meta with the counts the readers must report.
bool generate_input(const std::string &path, std::string &why)
{
    Surface s;
    const char *shared = getenv("GEO_SHARED_DATA");
    std::string model = std::string(shared ? shared : "../shared/data") + "/models/armadillo-26k.obj";
    if (load_base_model(model, s)) {
        fprintf(stderr, "bench_io: generating %s from %s\n", path.c_str(), model.c_str());
    } else {
        s = Surface();
        make_torus(s, 1600, 1000);
        fprintf(stderr, "bench_io: %s not found; generating %s from a torus grid\n", model.c_str(), path.c_str());
    }
    while (s.tri.size() / 3 < 2500000)
        subdivide(s);
    const size_t nv = s.pos.size() / 3, nt = s.tri.size() / 3;

    std::vector<float> nrm(3 * nv, 0.0f);
    for (size_t t = 0; t < nt; t++) {
        const float *a = &s.pos[3 * s.tri[3 * t]], *b = &s.pos[3 * s.tri[3 * t + 1]], *c = &s.pos[3 * s.tri[3 * t + 2]];
        float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        for (int k = 0; k < 3; k++)
            for (int j = 0; j < 3; j++)
                nrm[3 * s.tri[3 * t + k] + j] += n[j];
    }
    for (size_t i = 0; i < nv; i++) {
        float *n = &nrm[3 * i];
        float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (len > 0)
            for (int j = 0; j < 3; j++)
                n[j] /= len;
        else
            n[2] = 1;
    }

    double centre[3] = {0, 0, 0};
    for (size_t i = 0; i < nv; i++)
        for (int j = 0; j < 3; j++)
            centre[j] += s.pos[3 * i + j] / (double)nv;
    std::vector<float> uv(2 * nv);
    for (size_t i = 0; i < nv; i++) {
        double x = s.pos[3 * i] - centre[0], y = s.pos[3 * i + 1] - centre[1], z = s.pos[3 * i + 2] - centre[2];
        double r = std::sqrt(x * x + y * y + z * z);
        uv[2 * i] = static_cast<float>(std::atan2(z, x) / (2 * M_PI) + 0.5);
        uv[2 * i + 1] = static_cast<float>(r > 0 ? std::acos(std::max(-1.0, std::min(1.0, y / r))) / M_PI : 0.5);
    }
    // Triangles straddling the u wrap-around use seam copies (u + 1) of their
    // low-u corners: these are the vt entries beyond the first nv.
    std::vector<uint32_t> seam(nv, UINT32_MAX);
    std::vector<uint32_t> seam_source;
    std::vector<uint32_t> tex(s.tri.size());
    for (size_t t = 0; t < nt; t++) {
        float u[3];
        for (int k = 0; k < 3; k++)
            u[k] = uv[2 * s.tri[3 * t + k]];
        bool wraps = std::max({u[0], u[1], u[2]}) - std::min({u[0], u[1], u[2]}) > 0.5f;
        for (int k = 0; k < 3; k++) {
            uint32_t v = s.tri[3 * t + k];
            if (wraps && u[k] < 0.5f) {
                if (seam[v] == UINT32_MAX) {
                    seam[v] = static_cast<uint32_t>(nv + seam_source.size());
                    seam_source.push_back(v);
                }
                tex[3 * t + k] = seam[v];
            } else {
                tex[3 * t + k] = v;
            }
        }
    }

    std::string tmp = path + ".tmp." + std::to_string(getpid());
    FILE *f = fopen(tmp.c_str(), "wb");
    if (!f) {
        why = "cannot create " + tmp + ": " + strerror(errno);
        return false;
    }
    TextBuffer out(f);
    out.put("# libgeo bench_io input: subdivided model, v/vt/vn triangles\n");
    for (size_t i = 0; i < nv; i++) {
        out.put("v");
        for (int j = 0; j < 3; j++)
            out.real(s.pos[3 * i + j], 7);
        out.ch('\n');
    }
    for (size_t i = 0; i < nv + seam_source.size(); i++) {
        out.put("vt");
        const float *t = &uv[2 * (i < nv ? i : seam_source[i - nv])];
        out.real(i < nv ? t[0] : t[0] + 1.0f, 6);
        out.real(t[1], 6);
        out.ch('\n');
    }
    for (size_t i = 0; i < nv; i++) {
        out.put("vn");
        for (int j = 0; j < 3; j++)
            out.real(nrm[3 * i + j], 6);
        out.ch('\n');
    }
    for (size_t t = 0; t < nt; t++) {
        out.ch('f');
        for (int k = 0; k < 3; k++) {
            out.ch(' ');
            out.index(s.tri[3 * t + k] + 1);
            out.ch('/');
            out.index(tex[3 * t + k] + 1);
            out.ch('/');
            out.index(s.tri[3 * t + k] + 1);
        }
        out.ch('\n');
    }
    out.flush();
    bool ok = out.ok && fflush(f) == 0;
    long bytes = ftell(f);
    ok = fclose(f) == 0 && ok;
    if (!ok || rename(tmp.c_str(), path.c_str()) != 0) {
        why = "cannot write " + path + ": " + strerror(errno);
        unlink(tmp.c_str());
        return false;
    }
    FILE *m = fopen(meta_path(path).c_str(), "w");
    if (!m) {
        why = "cannot write " + meta_path(path);
        return false;
    }
    fprintf(m, "%zu %zu %zu %zu %zu %ld\n", nv, nv + seam_source.size(), nv, nt, nv + seam_source.size(), bytes);
    fclose(m);
    return true;
}

// ---------------------------------------------------------------- children

struct Sample {
    int ok;               // the measured operation succeeded
    double cpu, wall, rss_mb;      // read: user+sys, wall, peak RSS after reading
    double wcpu, wwall, wrss_mb;   // write (when the child also writes)
    double base_rss_mb;   // resident size when the child started
    double arrays_mb;     // bytes of the arrays the reader returned
    uint64_t vertices, faces, written_bytes;
    int verified;         // -1 not checked, 0 mismatch, 1 bit-exact
    char msg[600];
    char verify_msg[300];
};

double current_rss_mb()
{
    long pages = 0, resident = 0;
    FILE *f = fopen("/proc/self/statm", "r");
    if (f) {
        if (fscanf(f, "%ld %ld", &pages, &resident) != 2)
            resident = 0;
        fclose(f);
    }
    return resident * (double)sysconf(_SC_PAGESIZE) / (1024.0 * 1024.0);
}

uint64_t file_size(const std::string &path)
{
    struct stat st;
    return stat(path.c_str(), &st) == 0 ? (uint64_t)st.st_size : 0;
}

// Runs fn in a forked child and returns what it filled in. A child killed by
// a signal (crash, timeout) comes back with ok = 0 and the reason.
Sample run_child(const std::function<void(Sample &)> &fn)
{
    Sample s{};
    s.verified = -1;
    int fds[2];
    if (pipe(fds) != 0) {
        snprintf(s.msg, sizeof s.msg, "pipe: %s", strerror(errno));
        return s;
    }
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid < 0) {
        snprintf(s.msg, sizeof s.msg, "fork: %s", strerror(errno));
        close(fds[0]);
        close(fds[1]);
        return s;
    }
    if (pid == 0) {
        close(fds[0]);
        alarm(kChildTimeoutSeconds);
        Sample r{};
        r.verified = -1;
        r.base_rss_mb = current_rss_mb();
        fn(r);
        const char *p = reinterpret_cast<const char *>(&r);
        size_t left = sizeof r;
        while (left) {
            ssize_t k = write(fds[1], p, left);
            if (k <= 0)
                break;
            p += k;
            left -= static_cast<size_t>(k);
        }
        _exit(0);
    }
    close(fds[1]);
    char *p = reinterpret_cast<char *>(&s);
    size_t got = 0;
    while (got < sizeof s) {
        ssize_t k = read(fds[0], p + got, sizeof s - got);
        if (k <= 0)
            break;
        got += static_cast<size_t>(k);
    }
    close(fds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    if (got != sizeof s) {
        s = Sample{};
        s.verified = -1;
        if (WIFSIGNALED(status))
            snprintf(s.msg, sizeof s.msg, "child killed by signal %d (%s)%s", WTERMSIG(status),
                     strsignal(WTERMSIG(status)), WTERMSIG(status) == SIGALRM ? ", timed out" : "");
        else
            snprintf(s.msg, sizeof s.msg, "child exited with status %d without a result", WEXITSTATUS(status));
    }
    return s;
}

struct Clock {
    double cpu = geo_cpu_seconds(), wall = geo_wall_seconds();
    double cpu_elapsed() const { return geo_cpu_seconds() - cpu; }
    double wall_elapsed() const { return geo_wall_seconds() - wall; }
};

double mb(uint64_t bytes) { return bytes / (1024.0 * 1024.0); }

uint64_t libgeo_array_bytes(const geo_mesh *m)
{
    uint64_t v = m->vertex_count, f = m->face_count, i = m->face_offsets ? m->face_offsets[f] : 0;
    uint64_t b = v * 12 + (f + 1) * 4 + i * 4;
    if (m->normals) b += v * 12;
    if (m->uvs) b += v * 8;
    if (m->colors) b += v * 16;
    if (m->vertex_origin) b += v * 4;
    if (m->face_materials) b += f * 4;
    if (m->face_smoothing) b += f * 4;
    if (m->line_offsets) b += (m->line_count + 1) * 4 + (uint64_t)m->line_offsets[m->line_count] * 4;
    b += (uint64_t)m->point_count * 4;
    return b;
}

bool same_floats(const float *a, const float *b, size_t n)
{
    if (!a || !b)
        return a == b;
    return memcmp(a, b, n * sizeof(float)) == 0;
}

// Independent of libgeo's reader: parses the written file's v/vt/vn lines
// with strtof (C locale) and compares them, in order, with the mesh arrays.
bool strtof_check(const std::string &path, const geo_mesh *m, std::string &why)
{
    FILE *f = fopen(path.c_str(), "rb");
    if (!f) {
        why = "cannot open written file";
        return false;
    }
    std::vector<char> line(1 << 16);
    uint64_t nv = 0, nt = 0, nn = 0, lineno = 0;
    bool ok = true;
    while (ok && fgets(line.data(), (int)line.size(), f)) {
        lineno++;
        const char *p = line.data();
        const float *expect = nullptr;
        int count = 0;
        if (p[0] == 'v' && p[1] == ' ') {
            expect = nv < m->vertex_count ? m->positions + 3 * nv : nullptr;
            count = 3, nv++;
        } else if (p[0] == 'v' && p[1] == 't' && p[2] == ' ') {
            expect = m->uvs && nt < m->vertex_count ? m->uvs + 2 * nt : nullptr;
            count = 2, nt++;
        } else if (p[0] == 'v' && p[1] == 'n' && p[2] == ' ') {
            expect = m->normals && nn < m->vertex_count ? m->normals + 3 * nn : nullptr;
            count = 3, nn++;
        } else {
            continue;
        }
        if (!expect) {
            why = "line " + std::to_string(lineno) + ": more elements than mesh vertices";
            ok = false;
            break;
        }
        char *q = const_cast<char *>(p + 2);
        for (int k = 0; k < count; k++) {
            float v = strtof(q, &q);
            if (memcmp(&v, &expect[k], sizeof v) != 0) {
                char b[200];
                snprintf(b, sizeof b, "line %llu: %.9g reads back as %.9g", (unsigned long long)lineno,
                         (double)expect[k], (double)v);
                why = b;
                ok = false;
                break;
            }
        }
    }
    fclose(f);
    if (ok && (nv != m->vertex_count || (m->uvs && nt != m->vertex_count) || (m->normals && nn != m->vertex_count))) {
        why = "element counts differ from the mesh (v " + std::to_string(nv) + ", vt " + std::to_string(nt) + ", vn " +
              std::to_string(nn) + ", vertices " + std::to_string(m->vertex_count) + ")";
        ok = false;
    }
    return ok;
}

void libgeo_child(Sample &r, const std::string &input, const InputMeta &meta, const std::string &out, bool verify)
{
    geo_mesh *m = nullptr;
    geo_read_stats stats;
    Clock c;
    geo_status st = geo_mesh_read(input.c_str(), nullptr, &m, &stats);
    r.cpu = c.cpu_elapsed(), r.wall = c.wall_elapsed(), r.rss_mb = bench_peak_rss_mb();
    if (st != GEO_OK) {
        snprintf(r.msg, sizeof r.msg, "read failed (%s): %s", geo_status_name(st), geo_last_error());
        return;
    }
    r.ok = 1;
    r.vertices = m->vertex_count, r.faces = m->face_count;
    r.arrays_mb = mb(libgeo_array_bytes(m));
    if (m->face_count != meta.faces || m->vertex_count != meta.welded || !geo_mesh_is_triangles(m) || !m->normals ||
        !m->uvs)
        snprintf(r.msg, sizeof r.msg,
                 "wrong result: %u vertices (expected %llu welded v/vt/vn), %u faces (expected %llu), %s, %s", m->vertex_count,
                 (unsigned long long)meta.welded, m->face_count, (unsigned long long)meta.faces,
                 geo_mesh_is_triangles(m) ? "triangles" : "not all triangles",
                 m->normals && m->uvs ? "normals+uvs" : "missing normals or uvs");
    if (out.empty())
        return;
    Clock w;
    st = geo_mesh_write(out.c_str(), m, nullptr);
    r.wcpu = w.cpu_elapsed(), r.wwall = w.wall_elapsed(), r.wrss_mb = bench_peak_rss_mb();
    if (st != GEO_OK) {
        r.ok = 0;
        snprintf(r.msg, sizeof r.msg, "write failed (%s): %s", geo_status_name(st), geo_last_error());
        return;
    }
    r.written_bytes = file_size(out);
    if (!verify)
        return;
    geo_mesh *back = nullptr;
    st = geo_mesh_read(out.c_str(), nullptr, &back, nullptr);
    std::string why;
    if (st != GEO_OK) {
        why = std::string("read-back failed: ") + geo_last_error();
    } else if (back->vertex_count != m->vertex_count || back->face_count != m->face_count) {
        why = "read-back has " + std::to_string(back->vertex_count) + " vertices, " + std::to_string(back->face_count) +
              " faces";
    } else if (!same_floats(back->positions, m->positions, 3 * (size_t)m->vertex_count) ||
               !same_floats(back->normals, m->normals, 3 * (size_t)m->vertex_count) ||
               !same_floats(back->uvs, m->uvs, 2 * (size_t)m->vertex_count)) {
        why = "read-back floats differ";
    } else if (memcmp(back->indices, m->indices, sizeof(uint32_t) * m->face_offsets[m->face_count]) != 0 ||
               memcmp(back->face_offsets, m->face_offsets, sizeof(uint32_t) * (m->face_count + 1)) != 0) {
        why = "read-back faces differ";
    } else if (!strtof_check(out, m, why)) {
        why = "strtof check: " + why;
    }
    if (back)
        geo_mesh_destroy(back);
    r.verified = why.empty();
    snprintf(r.verify_msg, sizeof r.verify_msg, "%s", why.empty() ? "bit-exact (libgeo read-back and strtof)" : why.c_str());
    geo_mesh_destroy(m);
}

void tinyobj_child(Sample &r, const std::string &input)
{
    tinyobj::ObjReader reader;
    Clock c;
    bool ok = reader.ParseFromFile(input); // default config, as applications call it
    r.cpu = c.cpu_elapsed(), r.wall = c.wall_elapsed(), r.rss_mb = bench_peak_rss_mb();
    if (!ok) {
        snprintf(r.msg, sizeof r.msg, "read failed: %s", reader.Error().c_str());
        return;
    }
    r.ok = 1;
    const auto &a = reader.GetAttrib();
    uint64_t bytes = (a.vertices.size() + a.normals.size() + a.texcoords.size() + a.colors.size()) * sizeof(tinyobj::real_t);
    r.vertices = a.vertices.size() / 3;
    for (const auto &shape : reader.GetShapes()) {
        r.faces += shape.mesh.num_face_vertices.size();
        bytes += shape.mesh.indices.size() * sizeof(tinyobj::index_t) +
                 shape.mesh.num_face_vertices.size() * sizeof(shape.mesh.num_face_vertices[0]) +
                 shape.mesh.material_ids.size() * sizeof(int) + shape.mesh.smoothing_group_ids.size() * sizeof(unsigned);
    }
    r.arrays_mb = mb(bytes);
}

void assimp_child(Sample &r, const std::string &input, const std::string &out)
{
    Assimp::Importer importer;
    Clock c;
    // JoinIdenticalVertices gives indexed vertices like libgeo's welded ones;
    // without it assimp returns one vertex per face corner.
    const aiScene *scene = importer.ReadFile(input, aiProcess_JoinIdenticalVertices);
    r.cpu = c.cpu_elapsed(), r.wall = c.wall_elapsed(), r.rss_mb = bench_peak_rss_mb();
    if (!scene) {
        snprintf(r.msg, sizeof r.msg, "read failed: %s", importer.GetErrorString());
        return;
    }
    r.ok = 1;
    uint64_t bytes = 0;
    for (unsigned i = 0; i < scene->mNumMeshes; i++) {
        const aiMesh *m = scene->mMeshes[i];
        r.vertices += m->mNumVertices, r.faces += m->mNumFaces;
        bytes += (uint64_t)m->mNumVertices * (12 + (m->mNormals ? 12 : 0) + (m->mTextureCoords[0] ? 12 : 0) +
                                              (m->mColors[0] ? 16 : 0));
        for (unsigned f = 0; f < m->mNumFaces; f++)
            bytes += sizeof(aiFace) + 4 * m->mFaces[f].mNumIndices;
    }
    r.arrays_mb = mb(bytes);
    if (out.empty())
        return;
    Assimp::Exporter exporter;
    Clock w;
    aiReturn ret = exporter.Export(scene, "objnomtl", out);
    r.wcpu = w.cpu_elapsed(), r.wwall = w.wall_elapsed(), r.wrss_mb = bench_peak_rss_mb();
    if (ret != aiReturn_SUCCESS) {
        r.ok = 0;
        snprintf(r.msg, sizeof r.msg, "export failed: %s", exporter.GetErrorString());
        return;
    }
    r.written_bytes = file_size(out);
}

std::string geo_binary()
{
    if (const char *env = getenv("GEO_BIN"))
        return env;
#ifdef GEO_CLI_PATH
    if (access(GEO_CLI_PATH, X_OK) == 0)
        return GEO_CLI_PATH;
#endif
    // The bench executable lives in <build>/bench, geo in <build>/cli.
    char self[4096];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    if (n > 0) {
        self[n] = 0;
        std::string dir(self);
        dir = dir.substr(0, dir.rfind('/'));
        return dir + "/../cli/geo";
    }
    return "geo";
}

// `geo convert IN OUT` as a separate process; its rusage comes from wait4.
Sample run_convert(const std::string &geo, const std::string &in, const std::string &out, const std::string &log)
{
    Sample s{};
    s.verified = -1;
    fflush(stdout);
    fflush(stderr);
    double w0 = geo_wall_seconds();
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
            close(fd);
        }
        alarm(kChildTimeoutSeconds);
        execl(geo.c_str(), "geo", "convert", in.c_str(), out.c_str(), (char *)nullptr);
        fprintf(stderr, "cannot run %s: %s\n", geo.c_str(), strerror(errno));
        _exit(127);
    }
    if (pid < 0) {
        snprintf(s.msg, sizeof s.msg, "fork: %s", strerror(errno));
        return s;
    }
    int status = 0;
    struct rusage ru;
    wait4(pid, &status, 0, &ru);
    s.wall = geo_wall_seconds() - w0;
    s.cpu = ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6 + ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6;
    s.rss_mb = ru.ru_maxrss / 1024.0;
    s.written_bytes = file_size(out);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        s.ok = 1;
    } else {
        std::string last;
        if (FILE *f = fopen(log.c_str(), "r")) {
            char line[512];
            while (fgets(line, sizeof line, f))
                last = line;
            fclose(f);
        }
        while (!last.empty() && last.back() == '\n')
            last.pop_back();
        if (WIFSIGNALED(status))
            snprintf(s.msg, sizeof s.msg, "geo convert killed by signal %d (%s)", WTERMSIG(status), strsignal(WTERMSIG(status)));
        else
            snprintf(s.msg, sizeof s.msg, "geo convert exit %d: %s", WEXITSTATUS(status), last.c_str());
    }
    return s;
}

// ---------------------------------------------------------------- report

struct Series {
    std::string name;
    std::vector<Sample> samples;
    std::string error;
    bool ok() const { return error.empty() && !samples.empty(); }
    double median(double Sample::*field) const
    {
        std::vector<double> v;
        for (const auto &s : samples)
            if (s.*field > 0)
                v.push_back(s.*field); // runs that did not measure this (assimp export) hold 0
        return bench_median(v.data(), v.size());
    }
};

// One measurement of a series; after a failure the series stops.
void measure(Series &s, int run, const std::function<Sample(int)> &one)
{
    if (!s.error.empty())
        return;
    Sample r = one(run);
    if (!r.ok) {
        s.error = r.msg;
        fprintf(stderr, "bench_io: %s: %s\n", s.name.c_str(), r.msg);
        return;
    }
    if (r.msg[0] && run == 0)
        fprintf(stderr, "bench_io: %s: %s\n", s.name.c_str(), r.msg);
    s.samples.push_back(r);
}

std::string load_average()
{
    char buf[64] = "?";
    if (FILE *f = fopen("/proc/loadavg", "r")) {
        if (fscanf(f, "%63s", buf) != 1)
            snprintf(buf, sizeof buf, "?");
        fclose(f);
    }
    return buf;
}

int env_int(const char *name, int fallback)
{
    const char *v = getenv(name);
    int n = v ? atoi(v) : 0;
    return n > 0 ? n : fallback;
}

} // namespace

int main()
{
    const int runs = env_int("GEO_BENCH_RUNS", 5);
    const int slow_runs = std::min(runs, env_int("GEO_BENCH_SLOW_RUNS", 3)); // assimp takes ~10x longer
    const std::string cache = bench_cache_dir();
    const std::string input = cache + "/" + kInputName;
    const std::string out_geo = cache + "/io-out-libgeo.obj", out_assimp = cache + "/io-out-assimp.obj";
    const std::string out_ply = cache + "/io-out-convert.ply";
    const std::string load_before = load_average();
    Clock total;

    InputMeta meta;
    if (!read_meta(input, meta)) {
        Clock c;
        std::string why;
        Sample g = run_child([&](Sample &r) {
            r.ok = generate_input(input, why);
            snprintf(r.msg, sizeof r.msg, "%s", why.c_str());
        });
        if (!g.ok || !read_meta(input, meta)) {
            fprintf(stderr, "bench_io: cannot generate the input: %s\n", g.msg);
            return 1;
        }
        fprintf(stderr, "bench_io: generated in %.1f s wall\n", c.wall_elapsed());
    }
    const double input_mb = mb(meta.bytes);

    // Runs are interleaved (one of each per round) so that the load other
    // processes put on the machine falls on every series alike.
    const std::string geo = geo_binary();
    Series geo_read{"libgeo read+write", {}, {}}, tiny{"tinyobjloader read", {}, {}};
    Series assimp{"assimp read+export", {}, {}}, convert{"geo convert", {}, {}};
    for (int i = 0; i < runs; i++) {
        measure(geo_read, i, [&](int run) {
            return run_child([&](Sample &r) { libgeo_child(r, input, meta, out_geo, run == 0); });
        });
        measure(tiny, i, [&](int) { return run_child([&](Sample &r) { tinyobj_child(r, input); }); });
        // assimp's export takes ~2x its import: measured in the first run only.
        if (i < slow_runs)
            measure(assimp, i, [&](int run) {
                return run_child([&](Sample &r) { assimp_child(r, input, run == 0 ? out_assimp : std::string()); });
            });
        measure(convert, i, [&](int) { return run_convert(geo, input, out_ply, cache + "/io-convert.log"); });
    }
    unlink(out_geo.c_str());
    unlink(out_assimp.c_str());
    unlink(out_ply.c_str());

    printf("input: %s\n       %.1f MB, %llu v, %llu vt, %llu vn, %llu triangles -> %llu welded v/vt/vn vertices\n",
           input.c_str(), input_mb, (unsigned long long)meta.positions, (unsigned long long)meta.texcoords,
           (unsigned long long)meta.normals, (unsigned long long)meta.faces, (unsigned long long)meta.welded);
    printf("medians of %d interleaved runs (assimp read %d, assimp export 1); each run in its own process; CPU = user+sys\n",
           runs, slow_runs);
    printf("load average before/after: %s / %s on %ld CPUs; bench took %.0f s wall\n\n", load_before.c_str(),
           load_average().c_str(), sysconf(_SC_NPROCESSORS_ONLN), total.wall_elapsed());
    printf("%-30s %8s %13s %8s %9s %9s %9s %9s %10s\n", "", "CPU s", "(min-max)", "wall s", "MB/s CPU", "MB/s wall",
           "peak RSS", "arrays", "CPU ratio");
    const double tiny_cpu = tiny.ok() ? tiny.median(&Sample::cpu) : 0;
    const double tiny_wall = tiny.ok() ? tiny.median(&Sample::wall) : 0;
    auto row = [&](const char *label, const Series &s, double Sample::*cpu, double Sample::*wall, double Sample::*rss,
                   double bytes_mb, bool arrays, bool ratio) {
        if (!s.ok()) {
            printf("%-30s failed: %s\n", label, s.error.empty() ? "no runs" : s.error.c_str());
            return;
        }
        double c = s.median(cpu), w = s.median(wall);
        double lo = 1e300, hi = 0;
        for (const auto &x : s.samples)
            if (x.*cpu > 0)
                lo = std::min(lo, x.*cpu), hi = std::max(hi, x.*cpu);
        char range[32];
        snprintf(range, sizeof range, "(%.2f-%.2f)", lo, hi);
        printf("%-30s %8.3f %13s %8.3f %9.0f %9.0f %7.0f MB", label, c, range, w, bytes_mb / c, bytes_mb / w,
               s.median(rss));
        if (arrays)
            printf(" %6.0f MB", s.median(&Sample::arrays_mb));
        else
            printf(" %9s", "");
        if (ratio && tiny_cpu > 0)
            printf(" %9.2fx", tiny_cpu / c);
        printf("\n");
    };
    row("read  libgeo", geo_read, &Sample::cpu, &Sample::wall, &Sample::rss_mb, input_mb, true, true);
    row("read  tinyobjloader", tiny, &Sample::cpu, &Sample::wall, &Sample::rss_mb, input_mb, true, true);
    row("read  assimp (+JoinIdentical)", assimp, &Sample::cpu, &Sample::wall, &Sample::rss_mb, input_mb, true, true);
    double geo_written = geo_read.ok() ? mb(geo_read.samples[0].written_bytes) : 0;
    double assimp_written = assimp.ok() ? mb(assimp.samples[0].written_bytes) : 0;
    row("write libgeo obj", geo_read, &Sample::wcpu, &Sample::wwall, &Sample::wrss_mb, geo_written, false, false);
    row("write assimp obj export", assimp, &Sample::wcpu, &Sample::wwall, &Sample::wrss_mb, assimp_written, false, false);
    row("geo convert big.obj big.ply", convert, &Sample::cpu, &Sample::wall, &Sample::rss_mb, input_mb, false, false);
    printf("\n(write rows: MB/s of the written file, %.1f MB libgeo, %.1f MB assimp; peak RSS includes the read;\n"
           " libgeo's writer syncs the file before renaming it into place, which the wall time includes.\n"
           " geo convert: whole process, MB/s of the OBJ read; CPU ratio = tinyobjloader CPU / this CPU)\n",
           geo_written, assimp_written);
    if (geo_read.ok() && geo_read.samples[0].verify_msg[0])
        printf("libgeo read-back of its own OBJ: %s\n", geo_read.samples[0].verify_msg);
    if (geo_read.ok() && geo_read.samples[0].msg[0])
        printf("libgeo read of the input: %s\n", geo_read.samples[0].msg);

    printf("\ngoals (judged on CPU time; wall time is shown but inflated whenever the load exceeds the CPUs):\n");
    auto verdict = [](bool pass) { return pass ? "PASS" : "FAIL"; };
    if (geo_read.ok() && tiny_cpu > 0) {
        double ratio = tiny_cpu / geo_read.median(&Sample::cpu);
        printf("  read >= 6x faster than tinyobjloader:     CPU %.2fx  %s   (wall %.2fx)\n", ratio, verdict(ratio >= 6),
               tiny_wall / geo_read.median(&Sample::wall));
        double rss = geo_read.median(&Sample::rss_mb), arrays = geo_read.median(&Sample::arrays_mb);
        double base = geo_read.median(&Sample::base_rss_mb);
        printf("  peak RSS <= 1.1x output arrays:           %.0f MB / %.0f MB = %.2fx  %s   (%.0f MB process baseline"
               " included)\n",
               rss, arrays, rss / arrays, verdict(rss <= 1.1 * arrays), base);
        double wcpu = geo_written / geo_read.median(&Sample::wcpu), wwall = geo_written / geo_read.median(&Sample::wwall);
        bool exact = geo_read.samples[0].verified == 1;
        printf("  writer >= 400 MB/s, bit-exact read-back:  CPU %.0f MB/s, %s  %s   (wall %.0f MB/s incl. fsync)\n", wcpu,
               exact ? "bit-exact" : "NOT bit-exact", verdict(wcpu >= 400 && exact), wwall);
    } else {
        printf("  read/RSS/writer goals: not measurable (%s)\n",
               geo_read.ok() ? "tinyobjloader failed" : geo_read.error.c_str());
    }
    if (convert.ok() && tiny_cpu > 0) {
        double cw = convert.median(&Sample::wall), cc = convert.median(&Sample::cpu);
        printf("  geo convert <= 1/4 of tinyobjloader load: CPU %.3f s / %.3f s = %.2f  %s   (wall %.3f s / %.3f s = %.2f)\n",
               cc, tiny_cpu, cc / tiny_cpu, verdict(cc <= tiny_cpu / 4), cw, tiny_wall, cw / tiny_wall);
    } else {
        printf("  geo convert goal: not measurable (%s)\n", convert.ok() ? "tinyobjloader failed" : convert.error.c_str());
    }
    return 0;
}
