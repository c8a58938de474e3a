/* Wavefront OBJ writing (book §8.2): one vertex per welded mesh vertex, so a
 * corner names the same index for v, vt and vn; groups, materials (the MTL
 * library beside the file, by mtl.c) and smoothing groups are written as
 * statements before the faces they start at. */
#include <errno.h>
#include <stdlib.h>

#include "geo/io.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/formats.h"
#include "internal/obj_text.h"

/* One corner in the form shared by f, l and p: i, i/i, i//i or i/i/i (the
 * same welded index for v, vt and vn), formatted once. */
static inline void put_corner(obj_writer *w, uint32_t index, bool uvs, bool normals)
{
    char tmp[10];
    int n = u32_digits(index + 1, tmp);
    const char *d = tmp + 10 - n;
    char *p = w->buf + w->len;
    memcpy(p, d, (size_t)n);
    p += n;
    if (uvs || normals) {
        *p++ = '/';
        if (uvs) {
            memcpy(p, d, (size_t)n);
            p += n;
        }
        if (normals) {
            *p++ = '/';
            memcpy(p, d, (size_t)n);
            p += n;
        }
    }
    w->len = (size_t)(p - w->buf);
}

/* "<dir>/<stem>.mtl" beside `path`. */
static char *mtl_path_for(const geo_allocator *a, const char *path)
{
    size_t n = strlen(path);
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(path, '.');
    size_t stem = (dot && (!slash || dot > slash)) ? (size_t)(dot - path) : n;
    char *p = geo_alloc(a, stem + 5);
    if (p) {
        memcpy(p, path, stem);
        memcpy(p + stem, ".mtl", 5);
    }
    return p;
}

static int compare_groups(const void *a, const void *b)
{
    const geo_group *x = *(const geo_group *const *)a, *y = *(const geo_group *const *)b;
    if (x->first_face != y->first_face)
        return x->first_face < y->first_face ? -1 : 1;
    return x < y ? -1 : x > y;
}

geo_status geo_obj_write_stream(FILE *out, const char *path, const geo_mesh *mesh, const geo_write_options *options)
{
    const char *name = path ? path : "<stdout>";
    const bool normals = mesh->normals && !options->no_normals;
    const bool uvs = mesh->uvs && !options->no_uvs;
    const bool colors = mesh->colors && !options->no_colors;
    const bool materials = mesh->material_count && !options->no_materials;
    const size_t nv = mesh->vertex_count;
    if ((normals && !all_finite(mesh->normals, nv * 3)) || (uvs && !all_finite(mesh->uvs, nv * 2)) ||
        (colors && !all_finite(mesh->colors, nv * 4)))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: mesh has a non-finite normal, uv or colour", name);

    const geo_allocator *a = mesh->allocator;
    const size_t groups_bytes = ((size_t)mesh->group_count + 1) * sizeof(const geo_group *);
    char *buf = geo_alloc(a, WRITE_CHUNK + WRITE_SLACK);
    const geo_group **groups = geo_alloc(a, groups_bytes);
    char *mtl_path = NULL;
    geo_status s = GEO_OK;
    if (!buf || !groups) {
        s = geo_fail_oom();
        goto done;
    }
    obj_writer w = {out, buf, 0, false};
    geo_obj_put_text(&w, "# libgeo " GEO_VERSION_STRING "\n");
    if (materials && path) {
        mtl_path = mtl_path_for(a, path);
        if (!mtl_path) {
            s = geo_fail_oom();
            goto done;
        }
        s = geo_mtl_write(mtl_path, mesh, buf);
        if (s)
            goto done;
        const char *slash = strrchr(mtl_path, '/');
        geo_obj_put_text(&w, "mtllib ");
        geo_obj_put_text(&w, slash ? slash + 1 : mtl_path);
        geo_obj_put_text(&w, "\n");
    }

    for (size_t i = 0; i < nv; i++) {
        const float *p = mesh->positions + i * 3;
        reserve_out(&w, 8 + 6 * GEO_FLOAT_TEXT_MAX);
        put_char(&w, 'v');
        put_char(&w, ' ');
        put_float(&w, p[0]);
        put_char(&w, ' ');
        put_float(&w, p[1]);
        put_char(&w, ' ');
        put_float(&w, p[2]);
        if (colors) {
            const float *c = mesh->colors + i * 4;
            for (int k = 0; k < 3; k++) {
                put_char(&w, ' ');
                put_float(&w, c[k]);
            }
        }
        put_char(&w, '\n');
    }
    if (uvs)
        for (size_t i = 0; i < nv; i++)
            put_floats_line(&w, "vt", mesh->uvs + i * 2, 2);
    if (normals)
        for (size_t i = 0; i < nv; i++)
            put_floats_line(&w, "vn", mesh->normals + i * 3, 3);

    for (uint32_t g = 0; g < mesh->group_count; g++)
        groups[g] = &mesh->groups[g];
    qsort(groups, mesh->group_count, sizeof *groups, compare_groups);
    uint32_t next_group = 0;
    uint32_t material = GEO_NO_MATERIAL, smoothing = 0;
    const bool face_materials = materials && mesh->face_materials;
    for (uint32_t f = 0; f < mesh->face_count; f++) {
        while (next_group < mesh->group_count && groups[next_group]->first_face <= f) {
            const geo_group *g = groups[next_group++];
            if (g->first_face < f || (g->face_count == 0 && next_group < mesh->group_count &&
                                      groups[next_group]->first_face == f))
                continue; /* overlapping or empty ranges cannot be expressed */
            geo_obj_put_text(&w, "g ");
            geo_obj_put_text(&w, g->name && g->name[0] ? g->name : "default");
            geo_obj_put_text(&w, "\n");
        }
        if (face_materials && mesh->face_materials[f] != material) {
            material = mesh->face_materials[f];
            if (material < mesh->material_count) {
                geo_obj_put_text(&w, "usemtl ");
                geo_obj_put_text(&w, material_name(&mesh->materials[material]));
                geo_obj_put_text(&w, "\n");
            }
        }
        if (mesh->face_smoothing && mesh->face_smoothing[f] != smoothing) {
            smoothing = mesh->face_smoothing[f];
            reserve_out(&w, 16);
            put_char(&w, 's');
            put_char(&w, ' ');
            if (smoothing)
                put_u32(&w, smoothing);
            else
                geo_obj_put_text(&w, "off");
            put_char(&w, '\n');
        }
        const uint32_t *c = geo_mesh_face(mesh, f);
        uint32_t n = geo_mesh_face_size(mesh, f);
        reserve_out(&w, 4);
        put_char(&w, 'f');
        for (uint32_t k = 0; k < n; k++) {
            reserve_out(&w, 40);
            put_char(&w, ' ');
            put_corner(&w, c[k], uvs, normals);
        }
        put_char(&w, '\n');
    }
    for (uint32_t l = 0; l < mesh->line_count; l++) {
        reserve_out(&w, 4);
        put_char(&w, 'l');
        for (uint32_t i = mesh->line_offsets[l]; i < mesh->line_offsets[l + 1]; i++) {
            reserve_out(&w, 40);
            put_char(&w, ' ');
            put_corner(&w, mesh->line_indices[i], uvs, normals);
        }
        put_char(&w, '\n');
    }
    for (uint32_t i = 0; i < mesh->point_count; i++) {
        reserve_out(&w, 40);
        put_char(&w, 'p');
        put_char(&w, ' ');
        put_corner(&w, mesh->point_indices[i], uvs, normals);
        put_char(&w, '\n');
    }
    geo_obj_flush(&w);
    if (w.failed)
        s = geo_fail(GEO_ERR_IO, "%s: write failed: %s", name, strerror(errno));
done:
    geo_free(a, buf, WRITE_CHUNK + WRITE_SLACK);
    geo_free(a, (void *)groups, groups_bytes);
    geo_strfree(a, mtl_path);
    return s;
}

