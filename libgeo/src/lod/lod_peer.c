/* Peer simplifiers for cross-checking geo_lod_simplify: the checks and the
 * geo_mesh <-> triangle list conversion shared by both peers. The peers run
 * in the shim (internal/lod_peer.h); built without one, its stand-in
 * (src/openmesh_lod_missing.c, src/cgal_uv_missing.c) reports
 * GEO_ERR_UNSUPPORTED. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geo/lod_peer.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/lod_peer.h"
#include "lod/lod_options.h"

static const char *const backend_names[] = {"geo", "openmesh", "cgal"};

bool geo_lod_backend_available(geo_lod_backend backend)
{
    switch (backend) {
    case GEO_LOD_BACKEND_GEO: return true;
#ifdef GEO_HAVE_OPENMESH
    case GEO_LOD_BACKEND_OPENMESH: return true;
#endif
#ifdef GEO_HAVE_CGAL_LOD
    case GEO_LOD_BACKEND_CGAL: return true;
#endif
    default: return false;
    }
}

const char *geo_lod_backend_name(geo_lod_backend backend)
{
    return geo_enum_name(backend_names, GEO_COUNT_OF(backend_names), (int)backend);
}

geo_status geo_lod_backend_from_name(const char *name, geo_lod_backend *out)
{
    int value = 0;
    geo_status s = geo_enum_from_name(backend_names, GEO_COUNT_OF(backend_names), "backend", name, &value);
    if (!s)
        *out = (geo_lod_backend)value;
    return s;
}

/* The peers' half-edge structures hold an oriented 2-manifold only; OpenMesh
 * would print to stderr and drop the faces that do not fit, so refuse such
 * input here with the reason. */
static geo_status check_topology(const geo_mesh *mesh, const char *peer)
{
    geo_mesh_report r;
    geo_status s = geo_mesh_validate(mesh, &r);
    if (s)
        return s;
    if (r.manifold && r.oriented)
        return GEO_OK;
    return geo_fail(GEO_ERR_INVALID_DATA,
                    "simplify: the %s backend needs an oriented manifold mesh; this one has %llu non-manifold "
                    "edges, %u non-manifold vertices and %llu inconsistently oriented edges (the geo backend "
                    "simplifies such meshes where they are manifold)",
                    peer, (unsigned long long)r.nonmanifold_edges, r.nonmanifold_vertices,
                    (unsigned long long)r.inconsistent_edges);
}

static size_t triangle_list_bytes(uint64_t n)
{
    return ((size_t)n + 1) * 3 * sizeof(uint32_t);
}

/* Fan-triangulates the faces, leaving out triangles with a repeated corner,
 * into an array from the mesh's allocator (triangle_list_bytes of the fan
 * count). */
static geo_status triangle_list(const geo_mesh *mesh, uint32_t **out, uint32_t *count)
{
    uint64_t n = geo_mesh_triangle_count(mesh);
    if (n > UINT32_MAX / 3)
        return geo_fail(GEO_ERR_LIMIT, "simplify: %llu triangles exceed the limit", (unsigned long long)n);
    uint32_t *t = geo_alloc(mesh->allocator, triangle_list_bytes(n));
    if (!t)
        return geo_fail_oom();
    uint32_t k = 0;
    for (uint32_t f = 0; f < mesh->face_count; f++) {
        const uint32_t *c = geo_mesh_face(mesh, f);
        for (uint32_t i = 1; i + 1 < geo_mesh_face_size(mesh, f); i++) {
            uint32_t a = c[0], b = c[i], d = c[i + 1];
            if (a == b || b == d || a == d)
                continue;
            t[k * 3] = a, t[k * 3 + 1] = b, t[k * 3 + 2] = d;
            k++;
        }
    }
    *out = t;
    *count = k;
    return GEO_OK;
}

static geo_status result_mesh(const geo_mesh *like, const geo_lod_peer_job *job, geo_mesh **out)
{
    geo_mesh *r;
    geo_status s = geo_mesh_create(like->allocator, &r);
    if (s)
        return s;
    s = geo_mesh_reserve(r, job->out_vertex_count, job->out_triangle_count, job->out_triangle_count * 3);
    if (!s)
        s = geo_mesh_add_vertices(r, job->out_vertex_count, NULL);
    if (!s) {
        if (job->out_vertex_count)
            memcpy(r->positions, job->out_positions, (size_t)job->out_vertex_count * 3 * sizeof(float));
        s = geo_mesh_add_faces(r, job->out_triangles, job->out_triangle_count, 3);
    }
    if (!s)
        s = geo_mesh_remove_unreferenced(r, NULL);
    if (s) {
        geo_mesh_destroy(r);
        return s;
    }
    *out = r;
    return GEO_OK;
}

geo_status geo_lod_peer_simplify(geo_mesh *mesh, geo_lod_backend backend, const geo_lod_options *options,
                                 geo_lod_stats *stats)
{
    if (backend == GEO_LOD_BACKEND_GEO)
        return geo_lod_simplify(mesh, options, stats);
    if (backend != GEO_LOD_BACKEND_OPENMESH && backend != GEO_LOD_BACKEND_CGAL)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "simplify: unknown backend %d", (int)backend);
    double t0 = geo_wall_seconds();
    const char *peer = geo_lod_backend_name(backend);
    if (!geo_lod_backend_available(backend))
        return backend == GEO_LOD_BACKEND_OPENMESH ? geo_openmesh_lod_run(NULL) : geo_cgal_lod_run(NULL);
    geo_status s = geo_mesh_check(mesh);
    if (s)
        return s;
    geo_lod_stats st;
    memset(&st, 0, sizeof st);
    st.triangles_in = geo_mesh_triangle_count(mesh);
    st.vertices_in = mesh->vertex_count;
    /* geo_lod_simplify's rules: the same validation, default and target. */
    geo_lod_options o;
    uint64_t target;
    s = geo_lod_options_resolve(options, st.triangles_in, true, &o, &target);
    if (s)
        return s;
    st.triangles_target = target;
    double diag = geo_mesh_diagonal(mesh);
    if (st.triangles_in == 0 || (target >= st.triangles_in && o.max_error == 0)) {
        st.triangles_out = st.triangles_in;
        st.vertices_out = st.vertices_in;
        st.seconds = geo_wall_seconds() - t0;
        if (stats)
            *stats = st;
        return GEO_OK;
    }
    s = check_topology(mesh, peer);
    if (s)
        return s;

    geo_lod_peer_job job;
    memset(&job, 0, sizeof job);
    uint32_t *triangles = NULL;
    s = triangle_list(mesh, &triangles, &job.triangle_count);
    if (s)
        return s;
    job.vertex_count = mesh->vertex_count;
    job.positions = mesh->positions;
    job.triangles = triangles;
    job.target_triangles = target;
    job.max_error = o.max_error * diag;
    job.lock_border = o.lock_border;
    s = backend == GEO_LOD_BACKEND_OPENMESH ? geo_openmesh_lod_run(&job) : geo_cgal_lod_run(&job);
    geo_free(mesh->allocator, triangles, triangle_list_bytes(geo_mesh_triangle_count(mesh)));
    geo_mesh *r = NULL;
    if (!s)
        s = result_mesh(mesh, &job, &r);
    free(job.out_positions);
    free(job.out_triangles);
    if (s)
        return s;
    /* Swap contents so the caller's pointer now holds the result. */
    geo_mesh tmp = *mesh;
    *mesh = *r;
    *r = tmp;
    geo_mesh_destroy(r);

    st.triangles_out = mesh->face_count;
    st.vertices_out = mesh->vertex_count;
    st.collapses = job.collapses;
    st.locked_vertices = job.locked_vertices;
    st.error = job.error;
    st.error_relative = diag > 0 ? job.error / diag : 0;
    st.seconds = geo_wall_seconds() - t0;
    if (stats)
        *stats = st;
    return GEO_OK;
}
