/* Triangulating the polygon faces of a mesh: each face projected on a
 * plane, triangulated in 2D by geo_polygon2d_triangulate, and put back.
 * See geo_mesh_triangulate in geo/polygon.h. */
#include <math.h>
#include <string.h>

#include "geo/polygon.h"
#include "geo/vecmath.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/polygon.h"

/* Twice the vector area of a face (Newell's sum, taken about its first
 * corner so that models far from the origin keep their digits): its length
 * is twice the area of the face's projection on its best plane, which is
 * the face's area when it is planar. */
static void face_vector_area2(const float *positions, const uint32_t *corners, uint32_t n, double out[3])
{
    const float *o = positions + 3 * (size_t)corners[0];
    out[0] = out[1] = out[2] = 0;
    for (uint32_t i = 1; i + 1 < n; i++) {
        const float *p = positions + 3 * (size_t)corners[i], *q = positions + 3 * (size_t)corners[i + 1];
        double a[3] = {(double)p[0] - o[0], (double)p[1] - o[1], (double)p[2] - o[2]};
        double b[3] = {(double)q[0] - o[0], (double)q[1] - o[1], (double)q[2] - o[2]};
        double c[3];
        geo_d3_cross(a, b, c);
        for (int k = 0; k < 3; k++)
            out[k] += c[k];
    }
}

geo_status geo_mesh_triangulate(geo_mesh *mesh, const geo_triangulate_options *options,
                                geo_triangulate_stats *stats)
{
    geo_triangulate_options defaults = geo_triangulate_options_default();
    if (!options)
        options = &defaults;
    geo_triangulate_stats st;
    memset(&st, 0, sizeof st);
    geo_status s = geo_mesh_check(mesh);
    if (s)
        return s;
    double t0 = geo_cpu_seconds();
    double surface_after = 0, nonplanar_area = 0, nonplanar_surface = 0;
    double eps = geo_plane_tolerance(geo_mesh_diagonal(mesh));
    uint32_t old_faces = mesh->face_count;
    uint32_t old_index_count = mesh->face_offsets[old_faces];
    const geo_allocator *a = mesh->allocator;
    /* the faces' 2D triangulations use the mesh's allocator too */
    geo_triangulate_options face_options = *options;
    face_options.allocator = a;
    options = &face_options;
    const size_t face_bytes = ((size_t)old_faces + 1) * sizeof(uint32_t);
    const size_t index_bytes = ((size_t)old_index_count + 1) * sizeof(uint32_t);
    const bool had_materials = mesh->face_materials, had_smoothing = mesh->face_smoothing;
    uint32_t *old_offsets = geo_alloc(a, face_bytes);
    uint32_t *old_indices = geo_alloc(a, index_bytes);
    uint32_t *old_materials = had_materials ? geo_alloc(a, face_bytes) : NULL;
    uint32_t *old_smoothing = had_smoothing ? geo_alloc(a, face_bytes) : NULL;
    uint32_t *face_map = geo_alloc(a, face_bytes);
    index_list tris = {.allocator = a};
    point_list ring2d = {.allocator = a};
    uint32_t ring_offsets[2] = {0, 0};
    if (!old_offsets || !old_indices || !face_map || (mesh->face_materials && !old_materials) ||
        (mesh->face_smoothing && !old_smoothing)) {
        s = geo_fail_oom();
        goto done;
    }
    memcpy(old_offsets, mesh->face_offsets, ((size_t)old_faces + 1) * sizeof(uint32_t));
    memcpy(old_indices, mesh->indices, (size_t)old_index_count * sizeof(uint32_t));
    if (old_materials)
        memcpy(old_materials, mesh->face_materials, (size_t)old_faces * sizeof(uint32_t));
    if (old_smoothing)
        memcpy(old_smoothing, mesh->face_smoothing, (size_t)old_faces * sizeof(uint32_t));
    uint32_t groups = mesh->group_count;
    mesh->group_count = 0; /* so add_faces leaves the ranges alone; rebuilt below */
    mesh->face_count = 0;
    for (uint32_t f = 0; f < old_faces; f++) {
        face_map[f] = mesh->face_count;
        const uint32_t *corners = old_indices + old_offsets[f];
        uint32_t n = old_offsets[f + 1] - old_offsets[f];
        tris.n = 0;
        double normal2[3];
        face_vector_area2(mesh->positions, corners, n, normal2);
        double face_area = geo_d3_length(normal2) / 2;
        st.area_before += face_area;
        if (n == 3) {
            if (!list_push(&tris, corners[0]) || !list_push(&tris, corners[1]) || !list_push(&tris, corners[2])) {
                s = geo_fail_oom();
                goto restore;
            }
            st.area_after += face_area;
            surface_after += face_area;
        } else {
            geo_plane plane;
            if (geo_plane_from_polygon(mesh->positions, corners, n, &plane) != GEO_OK) {
                st.degenerate++;
                continue;
            }
            st.polygons++;
            double worst = 0;
            for (uint32_t i = 0; i < n; i++) {
                const float *p = mesh->positions + 3 * (size_t)corners[i];
                double q[3] = {p[0], p[1], p[2]};
                worst = fmax(worst, fabs(geo_plane_distance(&plane, q)));
            }
            if (worst > eps) {
                st.nonplanar++;
                nonplanar_area += face_area;
            }
            /* project on the dominant plane, keeping the winding */
            int axis = 0;
            for (int k = 1; k < 3; k++)
                if (fabs(plane.n[k]) > fabs(plane.n[axis]))
                    axis = k;
            int u = (axis + 1) % 3, v = (axis + 2) % 3;
            if (plane.n[axis] < 0) {
                int tmp = u;
                u = v;
                v = tmp;
            }
            /* A planar face keeps its exact float coordinates on the dominant
             * plane. A bent face goes on its own best plane instead: the
             * dominant plane's view of it is skewed by how far each corner is
             * off that plane, and can fold (a strongly bent quad may even
             * cross itself there). t1, t2, n is a right-handed frame, so the
             * winding is kept. */
            bool bent = worst > eps;
            double origin[3] = {0, 0, 0}, t1[3] = {0, 0, 0}, t2[3] = {0, 0, 0};
            if (bent) {
                const double *nn = plane.n;
                int least = 0;
                for (int k = 1; k < 3; k++)
                    if (fabs(nn[k]) < fabs(nn[least]))
                        least = k;
                double e[3] = {0, 0, 0};
                e[least] = 1;
                geo_d3_cross(nn, e, t1);
                double len = geo_d3_length(t1);
                for (int k = 0; k < 3; k++)
                    t1[k] /= len;
                geo_d3_cross(nn, t1, t2);
                const float *o = mesh->positions + 3 * (size_t)corners[0];
                for (int k = 0; k < 3; k++)
                    origin[k] = o[k];
            }
            ring2d.n = 0;
            for (uint32_t i = 0; i < n; i++) {
                const float *p = mesh->positions + 3 * (size_t)corners[i];
                double pu = p[u], pv = p[v];
                if (bent) {
                    double d[3] = {p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]};
                    pu = d[0] * t1[0] + d[1] * t1[1] + d[2] * t1[2];
                    pv = d[0] * t2[0] + d[1] * t2[1] + d[2] * t2[2];
                }
                uint32_t idx;
                if (!points_push(&ring2d, pu, pv, &idx)) {
                    s = geo_fail_oom();
                    goto restore;
                }
            }
            ring_offsets[1] = n;
            geo_polygon2d poly = {ring2d.xy, ring_offsets, 1};
            geo_triangulation t;
            geo_triangulate_stats fst;
            s = geo_polygon2d_triangulate_unchecked(&poly, options, &t, &fst);
            if (s == GEO_ERR_INVALID_DATA && options->method == GEO_TRIANGULATE_VECTOR) {
                /* the vector method takes simple polygons only; a face that
                 * crosses itself (in its plane) is ear-clipped, and counted */
                geo_triangulate_options ear = {.method = GEO_TRIANGULATE_EAR, .allocator = a};
                s = geo_polygon2d_triangulate_unchecked(&poly, &ear, &t, &fst);
                st.fallbacks++;
            }
            if (s)
                goto restore;
            if (t.triangle_count == 0) {
                st.degenerate++;
                geo_triangulation_free(&t);
                continue;
            }
            /* points added by the method become new vertices on the face's
             * plane, with the attributes of the nearest corner */
            uint32_t first_new = 0;
            if (t.point_count > n) {
                s = geo_mesh_add_vertices(mesh, t.point_count - n, &first_new);
                if (s) {
                    geo_triangulation_free(&t);
                    goto restore;
                }
                st.steiner_points += t.point_count - n;
                for (uint32_t k = n; k < t.point_count; k++) {
                    double pu = t.points[2 * k], pv = t.points[2 * k + 1];
                    uint32_t nearest = 0;
                    double best = INFINITY;
                    for (uint32_t i = 0; i < n; i++) {
                        double du = ring2d.xy[2 * i] - pu, dv = ring2d.xy[2 * i + 1] - pv;
                        if (du * du + dv * dv < best) {
                            best = du * du + dv * dv;
                            nearest = i;
                        }
                    }
                    uint32_t vtx = first_new + (k - n), src = corners[nearest];
                    float *dst = mesh->positions + 3 * (size_t)vtx;
                    if (bent) {
                        double q[3];
                        for (int c = 0; c < 3; c++)
                            q[c] = origin[c] + pu * t1[c] + pv * t2[c];
                        double off = geo_plane_distance(&plane, q);
                        for (int c = 0; c < 3; c++)
                            dst[c] = (float)(q[c] - off * plane.n[c]);
                    } else {
                        dst[u] = (float)pu;
                        dst[v] = (float)pv;
                        dst[axis] = (float)(-(plane.d + plane.n[u] * pu + plane.n[v] * pv) / plane.n[axis]);
                    }
                    if (mesh->normals)
                        memcpy(mesh->normals + 3 * (size_t)vtx, mesh->normals + 3 * (size_t)src, 3 * sizeof(float));
                    if (mesh->uvs)
                        memcpy(mesh->uvs + 2 * (size_t)vtx, mesh->uvs + 2 * (size_t)src, 2 * sizeof(float));
                    if (mesh->colors)
                        memcpy(mesh->colors + 4 * (size_t)vtx, mesh->colors + 4 * (size_t)src, 4 * sizeof(float));
                    if (mesh->vertex_origin)
                        mesh->vertex_origin[vtx] = mesh->vertex_origin[src];
                }
            }
            for (uint32_t k = 0; k < 3 * t.triangle_count; k++) {
                uint32_t p = t.triangles[k];
                if (!list_push(&tris, p < n ? corners[p] : first_new + (p - n))) {
                    geo_triangulation_free(&t);
                    s = geo_fail_oom();
                    goto restore;
                }
            }
            geo_triangulation_free(&t);
            /* each triangle measured on the face's plane (what a triangulation
             * must cover exactly) and in space (what the surface becomes) */
            double scale = face_area > 0 ? 1 / (2 * face_area) : 0;
            double unit[3] = {normal2[0] * scale, normal2[1] * scale, normal2[2] * scale};
            for (size_t k = 0; k < tris.n; k += 3) {
                double cross[3];
                face_vector_area2(mesh->positions, tris.v + k, 3, cross);
                double planar = fabs(geo_d3_dot(cross, unit)) / 2;
                double spatial = geo_d3_length(cross) / 2;
                st.area_after += planar;
                surface_after += spatial;
                if (worst > eps)
                    nonplanar_surface += spatial;
            }
        }
        uint32_t count = (uint32_t)(tris.n / 3);
        uint32_t first = mesh->face_count;
        s = geo_mesh_add_faces(mesh, tris.v, count, 3);
        if (s)
            goto restore;
        for (uint32_t k = first; k < mesh->face_count; k++) {
            if (old_materials)
                mesh->face_materials[k] = old_materials[f];
            if (old_smoothing)
                mesh->face_smoothing[k] = old_smoothing[f];
        }
    }
    face_map[old_faces] = mesh->face_count;
    mesh->group_count = groups;
    for (uint32_t g = 0; g < groups; g++) {
        geo_group *gr = &mesh->groups[g];
        uint32_t a = gr->first_face > old_faces ? old_faces : gr->first_face;
        uint32_t b = a + gr->face_count > old_faces ? old_faces : a + gr->face_count;
        gr->first_face = face_map[a];
        gr->face_count = face_map[b] - face_map[a];
    }
    st.triangles = mesh->face_count;
    st.surface_area_after = surface_after;
    st.nonplanar_area = nonplanar_area;
    st.nonplanar_surface_area = nonplanar_surface;
    st.deviation = st.area_before > 0 ? fabs(st.area_after - st.area_before) / st.area_before
                                      : (st.area_after > 0 ? 1.0 : 0.0);
    st.seconds = geo_cpu_seconds() - t0;
    if (stats)
        *stats = st;
    s = GEO_OK;
    goto done;
restore:
    /* put the original faces back so a failure leaves the mesh as it was */
    {
        geo_status keep = s;
        char message[1024];
        strncpy(message, geo_last_error(), sizeof message - 1);
        message[sizeof message - 1] = 0;
        mesh->face_count = 0;
        for (uint32_t f = 0; f < old_faces; f++) {
            if (geo_mesh_add_face(mesh, old_indices + old_offsets[f], old_offsets[f + 1] - old_offsets[f]))
                break;
            if (old_materials)
                mesh->face_materials[f] = old_materials[f];
            if (old_smoothing)
                mesh->face_smoothing[f] = old_smoothing[f];
        }
        mesh->group_count = groups;
        s = geo_fail(keep, "%s", message);
    }
done:
    geo_free(a, old_offsets, face_bytes);
    geo_free(a, old_indices, index_bytes);
    geo_free(a, old_materials, face_bytes);
    geo_free(a, old_smoothing, face_bytes);
    geo_free(a, face_map, face_bytes);
    geo_free(a, tris.v, tris.cap * sizeof *tris.v);
    geo_free(a, ring2d.xy, ring2d.cap * 2 * sizeof *ring2d.xy);
    return s;
}
