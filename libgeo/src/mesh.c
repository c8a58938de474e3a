/* geo_mesh: storage, building and basic queries (book §8.1). */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "geo/mesh.h"
#include "geo/vecmath.h"
#include "internal/alloc.h"
#include "internal/error.h"

/* ---- growable arrays --------------------------------------------------- */

/* Grows *array (of `elem` bytes each) so it holds at least `needed` elements,
 * doubling so appends are amortised O(1). Capacity is counted in elements. */
static geo_status grow(const geo_allocator *a, void **array, uint32_t *capacity, uint64_t needed,
                       size_t elem)
{
    if (needed <= *capacity && *array)
        return GEO_OK;
    if (needed > UINT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "mesh too large: %llu elements exceed the 32-bit limit",
                        (unsigned long long)needed);
    uint64_t cap = *capacity ? *capacity : 8;
    while (cap < needed)
        cap *= 2;
    if (cap > UINT32_MAX)
        cap = UINT32_MAX;
    void *p = geo_realloc(a, *array, geo_array_bytes(*capacity, elem), geo_array_bytes(cap, elem));
    if (!p)
        return geo_fail_oom();
    *array = p;
    *capacity = (uint32_t)cap;
    return GEO_OK;
}

/* Like grow() but for a family of parallel arrays sharing one capacity:
 * grows each non-NULL array of the vertex set to `cap` elements. */
static geo_status resize_array(const geo_allocator *a, float **array, uint32_t old_cap, uint32_t cap,
                               size_t components, bool zero_new)
{
    size_t old_bytes = geo_array_bytes(old_cap, components * sizeof(float));
    size_t new_bytes = geo_array_bytes(cap, components * sizeof(float));
    float *p = geo_realloc(a, *array, *array ? old_bytes : 0, new_bytes);
    if (!p)
        return geo_fail_oom();
    if (zero_new && new_bytes > old_bytes)
        memset((char *)p + old_bytes, 0, new_bytes - old_bytes);
    *array = p;
    return GEO_OK;
}

static geo_status grow_vertices(geo_mesh *m, uint64_t needed)
{
    if (needed <= m->vertex_capacity && m->positions)
        return GEO_OK;
    if (needed > UINT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "mesh too large: %llu vertices exceed the 32-bit limit",
                        (unsigned long long)needed);
    uint64_t cap = m->vertex_capacity ? m->vertex_capacity : 8;
    while (cap < needed)
        cap *= 2;
    if (cap > UINT32_MAX)
        cap = UINT32_MAX;
    uint32_t old = m->positions ? m->vertex_capacity : 0;
    uint32_t c = (uint32_t)cap;
    /* Every array of the vertex set grows to the same capacity, or (on
     * failure) the ones already grown shrink back, so vertex_capacity keeps
     * describing all of them and an allocator is told true sizes. */
    float **arrays[5] = {&m->positions, &m->normals, &m->uvs, &m->colors, (float **)&m->vertex_origin};
    static const size_t comps[5] = {3, 3, 2, 4, 1};
    int grown = 0;
    geo_status s = GEO_OK;
    for (; grown < 5; grown++) {
        if (grown > 0 && !*arrays[grown])
            continue;
        s = resize_array(m->allocator, arrays[grown], old, c, comps[grown], grown >= 1 && grown <= 3);
        if (s)
            break;
    }
    if (s) {
        for (int i = 0; i < grown; i++) {
            if (!*arrays[i])
                continue;
            if (old) {
                resize_array(m->allocator, arrays[i], c, old, comps[i], false);
            } else {
                geo_free(m->allocator, *arrays[i], geo_array_bytes(c, comps[i] * sizeof(float)));
                *arrays[i] = NULL;
            }
        }
        return s;
    }
    m->vertex_capacity = c;
    return GEO_OK;
}

static geo_status grow_faces(geo_mesh *m, uint64_t faces)
{
    uint32_t old = m->face_capacity;
    /* face_offsets holds faces + 1 entries: capacity counts faces. */
    uint32_t cap_offsets = old ? old + 1 : 0;
    if (faces <= old && m->face_offsets)
        return GEO_OK;
    uint32_t new_cap = old ? old : 8;
    while (new_cap < faces) {
        if (new_cap > UINT32_MAX / 2)
            return geo_fail(GEO_ERR_LIMIT, "mesh too large: more than 2^31 faces");
        new_cap *= 2;
    }
    uint32_t *offsets = geo_realloc(m->allocator, m->face_offsets, (size_t)cap_offsets * 4,
                                    ((size_t)new_cap + 1) * 4);
    if (!offsets)
        return geo_fail_oom();
    m->face_offsets = offsets;
    if (m->face_materials) {
        uint32_t *p = geo_realloc(m->allocator, m->face_materials, (size_t)old * 4, (size_t)new_cap * 4);
        if (!p)
            return geo_fail_oom();
        m->face_materials = p;
    }
    if (m->face_smoothing) {
        uint32_t *p = geo_realloc(m->allocator, m->face_smoothing, (size_t)old * 4, (size_t)new_cap * 4);
        if (!p)
            return geo_fail_oom();
        m->face_smoothing = p;
    }
    m->face_capacity = new_cap;
    return GEO_OK;
}

static char *dup_string(const geo_allocator *a, const char *s)
{
    if (!s)
        return NULL;
    size_t n = strlen(s) + 1;
    char *p = geo_alloc(a, n);
    if (p)
        memcpy(p, s, n);
    return p;
}

static void free_string(const geo_allocator *a, char *s)
{
    if (s)
        geo_free(a, s, strlen(s) + 1);
}

/* ---- lifetime ---------------------------------------------------------- */

geo_status geo_mesh_create(const geo_allocator *allocator, geo_mesh **out)
{
    *out = NULL;
    geo_mesh *m = geo_alloc(allocator, sizeof *m);
    if (!m)
        return geo_fail_oom();
    memset(m, 0, sizeof *m);
    m->allocator = allocator;
    if (grow_faces(m, 0) != GEO_OK) {
        geo_free(allocator, m, sizeof *m);
        return geo_fail_oom();
    }
    m->face_offsets[0] = 0;
    *out = m;
    return GEO_OK;
}

static void free_material(const geo_allocator *a, geo_material *mat)
{
    free_string(a, mat->name);
    free_string(a, mat->map_ambient);
    free_string(a, mat->map_diffuse);
    free_string(a, mat->map_specular);
    free_string(a, mat->map_shininess);
    free_string(a, mat->map_opacity);
    free_string(a, mat->map_bump);
}

static void free_groups_and_materials(geo_mesh *m)
{
    const geo_allocator *a = m->allocator;
    for (uint32_t i = 0; i < m->group_count; i++)
        free_string(a, m->groups[i].name);
    for (uint32_t i = 0; i < m->material_count; i++)
        free_material(a, &m->materials[i]);
    free_string(a, m->material_library);
    m->material_library = NULL;
    m->group_count = 0;
    m->material_count = 0;
}

void geo_mesh_destroy(geo_mesh *m)
{
    if (!m)
        return;
    const geo_allocator *a = m->allocator;
    size_t vc = m->vertex_capacity;
    free_groups_and_materials(m);
    geo_free(a, m->positions, vc * 12);
    geo_free(a, m->normals, vc * 12);
    geo_free(a, m->uvs, vc * 8);
    geo_free(a, m->colors, vc * 16);
    geo_free(a, m->vertex_origin, vc * 4);
    geo_free(a, m->face_offsets, ((size_t)m->face_capacity + 1) * 4);
    geo_free(a, m->face_materials, (size_t)m->face_capacity * 4);
    geo_free(a, m->face_smoothing, (size_t)m->face_capacity * 4);
    geo_free(a, m->indices, (size_t)m->index_capacity * 4);
    geo_free(a, m->line_offsets, (size_t)m->line_capacity * 4);
    geo_free(a, m->line_indices, (size_t)m->line_index_capacity * 4);
    geo_free(a, m->point_indices, (size_t)m->point_capacity * 4);
    geo_free(a, m->groups, (size_t)m->group_capacity * sizeof(geo_group));
    geo_free(a, m->materials, (size_t)m->material_capacity * sizeof(geo_material));
    geo_free(a, m, sizeof *m);
}

void geo_mesh_clear(geo_mesh *m)
{
    free_groups_and_materials(m);
    m->vertex_count = 0;
    m->face_count = 0;
    m->face_offsets[0] = 0;
    m->line_count = 0;
    if (m->line_offsets)
        m->line_offsets[0] = 0;
    m->point_count = 0;
}

geo_status geo_mesh_copy(const geo_mesh *src, geo_mesh **out)
{
    geo_mesh *m;
    geo_status s = geo_mesh_create(src->allocator, &m);
    if (s)
        return s;
    s = geo_mesh_append(m, src);
    if (!s && src->vertex_origin) {
        m->vertex_origin = geo_alloc(m->allocator, (size_t)m->vertex_capacity * 4);
        if (!m->vertex_origin)
            s = geo_fail_oom();
        else
            memcpy(m->vertex_origin, src->vertex_origin, (size_t)src->vertex_count * 4);
    }
    if (!s && src->material_library) {
        m->material_library = dup_string(m->allocator, src->material_library);
        if (!m->material_library)
            s = geo_fail_oom();
    }
    if (s) {
        geo_mesh_destroy(m);
        return s;
    }
    *out = m;
    return GEO_OK;
}

/* ---- building ---------------------------------------------------------- */

geo_status geo_mesh_reserve(geo_mesh *m, uint32_t vertices, uint32_t faces, uint32_t indices)
{
    geo_status s = grow_vertices(m, vertices);
    if (!s)
        s = grow_faces(m, faces);
    if (!s)
        s = grow(m->allocator, (void **)&m->indices, &m->index_capacity, indices, 4);
    return s;
}

geo_status geo_mesh_enable_attributes(geo_mesh *m, unsigned attributes)
{
    geo_status s = grow_vertices(m, m->vertex_count);
    uint32_t cap = m->vertex_capacity;
    if (!s && (attributes & GEO_ATTR_NORMAL) && !m->normals)
        s = resize_array(m->allocator, &m->normals, 0, cap, 3, true);
    if (!s && (attributes & GEO_ATTR_UV) && !m->uvs)
        s = resize_array(m->allocator, &m->uvs, 0, cap, 2, true);
    if (!s && (attributes & GEO_ATTR_COLOR) && !m->colors) {
        s = resize_array(m->allocator, &m->colors, 0, cap, 4, true);
        if (!s) /* opaque white, so enabling colours does not blacken a mesh */
            for (size_t i = 0; i < (size_t)cap * 4; i++)
                m->colors[i] = 1.0f;
    }
    return s;
}

void geo_mesh_drop_attributes(geo_mesh *m, unsigned attributes)
{
    size_t vc = m->vertex_capacity;
    if (attributes & GEO_ATTR_NORMAL) {
        geo_free(m->allocator, m->normals, vc * 12);
        m->normals = NULL;
    }
    if (attributes & GEO_ATTR_UV) {
        geo_free(m->allocator, m->uvs, vc * 8);
        m->uvs = NULL;
    }
    if (attributes & GEO_ATTR_COLOR) {
        geo_free(m->allocator, m->colors, vc * 16);
        m->colors = NULL;
    }
}

unsigned geo_mesh_attributes(const geo_mesh *m)
{
    return (m->normals ? GEO_ATTR_NORMAL : 0u) | (m->uvs ? GEO_ATTR_UV : 0u) |
           (m->colors ? GEO_ATTR_COLOR : 0u);
}

geo_status geo_mesh_add_vertices(geo_mesh *m, uint32_t count, uint32_t *first)
{
    uint64_t n = (uint64_t)m->vertex_count + count;
    geo_status s = grow_vertices(m, n);
    if (s)
        return s;
    uint32_t v0 = m->vertex_count;
    memset(m->positions + (size_t)v0 * 3, 0, (size_t)count * 12);
    if (m->normals)
        memset(m->normals + (size_t)v0 * 3, 0, (size_t)count * 12);
    if (m->uvs)
        memset(m->uvs + (size_t)v0 * 2, 0, (size_t)count * 8);
    if (m->colors)
        for (size_t i = (size_t)v0 * 4; i < (size_t)n * 4; i++)
            m->colors[i] = 1.0f;
    if (m->vertex_origin)
        for (uint32_t i = v0; i < (uint32_t)n; i++)
            m->vertex_origin[i] = i;
    m->vertex_count = (uint32_t)n;
    if (first)
        *first = v0;
    return GEO_OK;
}

geo_status geo_mesh_add_vertex(geo_mesh *m, float x, float y, float z, uint32_t *index)
{
    uint32_t v;
    geo_status s = geo_mesh_add_vertices(m, 1, &v);
    if (s)
        return s;
    m->positions[(size_t)v * 3 + 0] = x;
    m->positions[(size_t)v * 3 + 1] = y;
    m->positions[(size_t)v * 3 + 2] = z;
    if (index)
        *index = v;
    return GEO_OK;
}

static geo_status check_indices(const geo_mesh *m, const uint32_t *idx, uint64_t n)
{
    for (uint64_t i = 0; i < n; i++)
        if (idx[i] >= m->vertex_count)
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "vertex index %u out of range (%u vertices)",
                            idx[i], m->vertex_count);
    return GEO_OK;
}

geo_status geo_mesh_add_faces(geo_mesh *m, const uint32_t *indices, uint32_t face_count,
                              uint32_t corners_per_face)
{
    if (corners_per_face < 3)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "a face needs at least 3 corners, got %u",
                        corners_per_face);
    if (face_count == 0)
        return GEO_OK; /* indices may be NULL then, and memcpy must not see it */
    uint64_t n = (uint64_t)face_count * corners_per_face;
    uint64_t total = (uint64_t)m->face_offsets[m->face_count] + n;
    geo_status s = check_indices(m, indices, n);
    if (!s)
        s = grow_faces(m, (uint64_t)m->face_count + face_count);
    if (!s)
        s = grow(m->allocator, (void **)&m->indices, &m->index_capacity, total, 4);
    if (s)
        return s;
    uint32_t base = m->face_offsets[m->face_count];
    memcpy(m->indices + base, indices, (size_t)n * 4);
    for (uint32_t f = 0; f < face_count; f++) {
        uint32_t face = m->face_count + f;
        m->face_offsets[face + 1] = base + (f + 1) * corners_per_face;
        if (m->face_materials)
            m->face_materials[face] = m->face_count ? m->face_materials[m->face_count - 1]
                                                    : GEO_NO_MATERIAL;
        if (m->face_smoothing)
            m->face_smoothing[face] = 0;
    }
    m->face_count += face_count;
    if (m->group_count)
        m->groups[m->group_count - 1].face_count += face_count;
    return GEO_OK;
}

geo_status geo_mesh_add_face(geo_mesh *m, const uint32_t *corners, uint32_t corner_count)
{
    return geo_mesh_add_faces(m, corners, 1, corner_count);
}

geo_status geo_mesh_add_line(geo_mesh *m, const uint32_t *vertices, uint32_t count)
{
    if (count < 2)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "a polyline needs at least 2 vertices, got %u", count);
    geo_status s = check_indices(m, vertices, count);
    uint32_t base = m->line_count ? m->line_offsets[m->line_count] : 0;
    if (!s)
        s = grow(m->allocator, (void **)&m->line_offsets, &m->line_capacity,
                 (uint64_t)m->line_count + 2, 4);
    if (!s)
        s = grow(m->allocator, (void **)&m->line_indices, &m->line_index_capacity,
                 (uint64_t)base + count, 4);
    if (s)
        return s;
    memcpy(m->line_indices + base, vertices, (size_t)count * 4);
    m->line_offsets[m->line_count] = base;
    m->line_offsets[m->line_count + 1] = base + count;
    m->line_count++;
    return GEO_OK;
}

geo_status geo_mesh_add_point(geo_mesh *m, uint32_t vertex)
{
    geo_status s = check_indices(m, &vertex, 1);
    if (!s)
        s = grow(m->allocator, (void **)&m->point_indices, &m->point_capacity,
                 (uint64_t)m->point_count + 1, 4);
    if (s)
        return s;
    m->point_indices[m->point_count++] = vertex;
    return GEO_OK;
}

geo_status geo_mesh_begin_group(geo_mesh *m, const char *name)
{
    geo_status s = grow(m->allocator, (void **)&m->groups, &m->group_capacity,
                        (uint64_t)m->group_count + 1, sizeof(geo_group));
    if (s)
        return s;
    char *copy = dup_string(m->allocator, name ? name : "");
    if (!copy)
        return geo_fail_oom();
    geo_group *g = &m->groups[m->group_count++];
    g->name = copy;
    g->first_face = m->face_count;
    g->face_count = 0;
    return GEO_OK;
}

void geo_material_init(geo_material *mat)
{
    memset(mat, 0, sizeof *mat);
    for (int i = 0; i < 3; i++) {
        mat->ambient[i] = 0.0f;
        mat->diffuse[i] = 0.8f;
        mat->specular[i] = 0.0f;
        mat->emissive[i] = 0.0f;
    }
    mat->shininess = 0.0f;
    mat->opacity = 1.0f;
    mat->ior = 1.0f;
    mat->illum = 2;
}

geo_status geo_mesh_add_material(geo_mesh *m, const geo_material *src, uint32_t *index)
{
    geo_status s = grow(m->allocator, (void **)&m->materials, &m->material_capacity,
                        (uint64_t)m->material_count + 1, sizeof(geo_material));
    if (s)
        return s;
    const geo_allocator *a = m->allocator;
    geo_material mat = *src;
    mat.name = dup_string(a, src->name ? src->name : "");
    mat.map_ambient = dup_string(a, src->map_ambient);
    mat.map_diffuse = dup_string(a, src->map_diffuse);
    mat.map_specular = dup_string(a, src->map_specular);
    mat.map_shininess = dup_string(a, src->map_shininess);
    mat.map_opacity = dup_string(a, src->map_opacity);
    mat.map_bump = dup_string(a, src->map_bump);
    if (!mat.name || (src->map_ambient && !mat.map_ambient) || (src->map_diffuse && !mat.map_diffuse) ||
        (src->map_specular && !mat.map_specular) || (src->map_shininess && !mat.map_shininess) ||
        (src->map_opacity && !mat.map_opacity) || (src->map_bump && !mat.map_bump)) {
        free_material(a, &mat);
        return geo_fail_oom();
    }
    m->materials[m->material_count] = mat;
    if (index)
        *index = m->material_count;
    m->material_count++;
    return GEO_OK;
}

static geo_status enable_face_materials(geo_mesh *m)
{
    if (m->face_materials)
        return GEO_OK;
    m->face_materials = geo_alloc(m->allocator, (size_t)m->face_capacity * 4);
    if (!m->face_materials)
        return geo_fail_oom();
    for (uint32_t f = 0; f < m->face_capacity; f++)
        m->face_materials[f] = GEO_NO_MATERIAL;
    return GEO_OK;
}

static uint32_t find_material(const geo_mesh *m, const char *name)
{
    for (uint32_t i = 0; i < m->material_count; i++)
        if (strcmp(m->materials[i].name, name) == 0)
            return i;
    return GEO_NO_MATERIAL;
}

geo_status geo_mesh_append(geo_mesh *dst, const geo_mesh *src)
{
    if (dst == src)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "cannot append a mesh to itself");
    uint32_t v0 = dst->vertex_count, f0 = dst->face_count;
    uint32_t i0 = dst->face_offsets[f0];
    uint64_t ni = (uint64_t)i0 + src->face_offsets[src->face_count];
    if (ni > UINT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "mesh too large: more than 2^32 indices");
    geo_status s = geo_mesh_enable_attributes(dst, geo_mesh_attributes(src));
    if (!s)
        s = geo_mesh_add_vertices(dst, src->vertex_count, NULL);
    if (!s)
        s = grow_faces(dst, (uint64_t)f0 + src->face_count);
    if (!s)
        s = grow(dst->allocator, (void **)&dst->indices, &dst->index_capacity, ni, 4);
    if (!s && src->face_materials)
        s = enable_face_materials(dst);
    if (!s && src->face_smoothing && !dst->face_smoothing) {
        dst->face_smoothing = geo_alloc(dst->allocator, (size_t)dst->face_capacity * 4);
        if (!dst->face_smoothing)
            s = geo_fail_oom();
        else
            memset(dst->face_smoothing, 0, (size_t)dst->face_capacity * 4);
    }
    if (s)
        return s;
    size_t n = src->vertex_count;
    memcpy(dst->positions + (size_t)v0 * 3, src->positions, n * 12);
    if (src->normals)
        memcpy(dst->normals + (size_t)v0 * 3, src->normals, n * 12);
    if (src->uvs)
        memcpy(dst->uvs + (size_t)v0 * 2, src->uvs, n * 8);
    if (src->colors)
        memcpy(dst->colors + (size_t)v0 * 4, src->colors, n * 16);

    for (uint32_t f = 0; f <= src->face_count; f++)
        dst->face_offsets[f0 + f] = i0 + src->face_offsets[f];
    for (uint32_t i = 0; i < src->face_offsets[src->face_count]; i++)
        dst->indices[i0 + i] = src->indices[i] + v0;
    dst->face_count = f0 + src->face_count;

    /* Materials: merged by name so appending parts of one model keeps one table. */
    if (src->face_materials) {
        uint32_t *map = geo_alloc(dst->allocator, ((size_t)src->material_count + 1) * 4);
        if (!map)
            return geo_fail_oom();
        for (uint32_t i = 0; i < src->material_count && !s; i++) {
            map[i] = find_material(dst, src->materials[i].name);
            if (map[i] == GEO_NO_MATERIAL)
                s = geo_mesh_add_material(dst, &src->materials[i], &map[i]);
        }
        for (uint32_t f = 0; f < src->face_count && !s; f++) {
            uint32_t id = src->face_materials[f];
            dst->face_materials[f0 + f] = id < src->material_count ? map[id] : GEO_NO_MATERIAL;
        }
        geo_free(dst->allocator, map, ((size_t)src->material_count + 1) * 4);
    } else if (dst->face_materials) {
        for (uint32_t f = 0; f < src->face_count; f++)
            dst->face_materials[f0 + f] = GEO_NO_MATERIAL;
    } else {
        for (uint32_t i = 0; i < src->material_count && !s; i++)
            if (find_material(dst, src->materials[i].name) == GEO_NO_MATERIAL)
                s = geo_mesh_add_material(dst, &src->materials[i], NULL);
    }
    if (dst->face_smoothing)
        for (uint32_t f = 0; f < src->face_count; f++)
            dst->face_smoothing[f0 + f] = src->face_smoothing ? src->face_smoothing[f] : 0;

    for (uint32_t g = 0; g < src->group_count && !s; g++) {
        s = geo_mesh_begin_group(dst, src->groups[g].name);
        if (!s) {
            dst->groups[dst->group_count - 1].first_face = f0 + src->groups[g].first_face;
            dst->groups[dst->group_count - 1].face_count = src->groups[g].face_count;
        }
    }
    if (!s && src->line_count) {
        /* All polylines at once: one growth, no per-line scratch. */
        uint32_t l0 = dst->line_count, base = l0 ? dst->line_offsets[l0] : 0;
        uint32_t n = src->line_offsets[src->line_count];
        s = grow(dst->allocator, (void **)&dst->line_offsets, &dst->line_capacity,
                 (uint64_t)l0 + src->line_count + 1, 4);
        if (!s)
            s = grow(dst->allocator, (void **)&dst->line_indices, &dst->line_index_capacity,
                     (uint64_t)base + n, 4);
        if (s)
            return s;
        for (uint32_t l = 0; l <= src->line_count; l++)
            dst->line_offsets[l0 + l] = base + src->line_offsets[l];
        for (uint32_t i = 0; i < n; i++)
            dst->line_indices[base + i] = src->line_indices[i] + v0;
        dst->line_count = l0 + src->line_count;
    }
    for (uint32_t p = 0; p < src->point_count && !s; p++)
        s = geo_mesh_add_point(dst, src->point_indices[p] + v0);
    return s;
}

/* ---- queries ----------------------------------------------------------- */

bool geo_mesh_is_triangles(const geo_mesh *m)
{
    if (m->face_offsets[m->face_count] != (uint64_t)m->face_count * 3)
        return false;
    for (uint32_t f = 0; f < m->face_count; f++)
        if (geo_mesh_face_size(m, f) != 3)
            return false;
    return true;
}

uint64_t geo_mesh_triangle_count(const geo_mesh *m)
{
    uint64_t t = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        uint32_t n = geo_mesh_face_size(m, f);
        t += n >= 3 ? n - 2 : 0;
    }
    return t;
}

void geo_mesh_bounds(const geo_mesh *m, geo_bounds *out)
{
    memset(out, 0, sizeof *out);
    if (m->vertex_count == 0)
        return;
    const float *p = m->positions;
    geo_vec3 lo = geo_v3_load(p), hi = lo;
    for (uint32_t i = 1; i < m->vertex_count; i++) {
        geo_vec3 v = geo_v3_load(p + (size_t)i * 3);
        lo = geo_v3_min(lo, v);
        hi = geo_v3_max(hi, v);
    }
    geo_v3_store(lo, out->min);
    geo_v3_store(hi, out->max);

    /* Ritter's bounding sphere: start from a far pair of points, then grow
     * the sphere to take in every point that lies outside. Within ~5% of the
     * minimal sphere, one pass, exact containment. Done in double so the
     * final radius really contains every float point. */
    double c[3], r;
    uint32_t a = 0, b = 0;
    double best = -1;
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        double d = 0;
        for (int k = 0; k < 3; k++) {
            double t = (double)p[(size_t)i * 3 + k] - p[k];
            d += t * t;
        }
        if (d > best) {
            best = d;
            a = i;
        }
    }
    best = -1;
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        double d = 0;
        for (int k = 0; k < 3; k++) {
            double t = (double)p[(size_t)i * 3 + k] - p[(size_t)a * 3 + k];
            d += t * t;
        }
        if (d > best) {
            best = d;
            b = i;
        }
    }
    for (int k = 0; k < 3; k++)
        c[k] = 0.5 * ((double)p[(size_t)a * 3 + k] + p[(size_t)b * 3 + k]);
    r = 0.5 * sqrt(best);
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        double d[3], len2 = 0;
        for (int k = 0; k < 3; k++) {
            d[k] = p[(size_t)i * 3 + k] - c[k];
            len2 += d[k] * d[k];
        }
        if (len2 > r * r) {
            double len = sqrt(len2);
            double nr = 0.5 * (r + len);
            for (int k = 0; k < 3; k++)
                c[k] += d[k] * ((nr - r) / len);
            r = nr;
        }
    }
    /* Absorb rounding so every point is inside the float sphere. */
    double worst = 0;
    for (uint32_t i = 0; i < m->vertex_count; i++) {
        double len2 = 0;
        for (int k = 0; k < 3; k++) {
            double t = p[(size_t)i * 3 + k] - (double)(float)c[k];
            len2 += t * t;
        }
        if (len2 > worst)
            worst = len2;
    }
    for (int k = 0; k < 3; k++)
        out->center[k] = (float)c[k];
    out->radius = (float)sqrt(worst);
    if ((double)out->radius * out->radius < worst)
        out->radius = nextafterf(out->radius, INFINITY);
}

double geo_mesh_diagonal(const geo_mesh *m)
{
    geo_bounds b;
    geo_mesh_bounds(m, &b);
    double d = 0;
    for (int k = 0; k < 3; k++)
        d += ((double)b.max[k] - b.min[k]) * ((double)b.max[k] - b.min[k]);
    return sqrt(d);
}

double geo_mesh_area(const geo_mesh *m)
{
    double area = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t n = geo_mesh_face_size(m, f);
        const float *p0 = m->positions + (size_t)c[0] * 3;
        for (uint32_t i = 1; i + 1 < n; i++) {
            const float *p1 = m->positions + (size_t)c[i] * 3, *p2 = m->positions + (size_t)c[i + 1] * 3;
            double e1[3], e2[3];
            for (int k = 0; k < 3; k++) {
                e1[k] = (double)p1[k] - p0[k];
                e2[k] = (double)p2[k] - p0[k];
            }
            double x = e1[1] * e2[2] - e1[2] * e2[1];
            double y = e1[2] * e2[0] - e1[0] * e2[2];
            double z = e1[0] * e2[1] - e1[1] * e2[0];
            area += 0.5 * sqrt(x * x + y * y + z * z);
        }
    }
    return area;
}

double geo_mesh_volume(const geo_mesh *m)
{
    /* Sum of signed tetrahedra from the origin (divergence theorem). */
    double vol = 0;
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t n = geo_mesh_face_size(m, f);
        const float *a = m->positions + (size_t)c[0] * 3;
        for (uint32_t i = 1; i + 1 < n; i++) {
            const float *b = m->positions + (size_t)c[i] * 3, *d = m->positions + (size_t)c[i + 1] * 3;
            vol += (double)a[0] * ((double)b[1] * d[2] - (double)b[2] * d[1]) -
                   (double)a[1] * ((double)b[0] * d[2] - (double)b[2] * d[0]) +
                   (double)a[2] * ((double)b[0] * d[1] - (double)b[1] * d[0]);
        }
    }
    return vol / 6.0;
}

geo_status geo_mesh_check(const geo_mesh *m)
{
    if (!m->face_offsets || m->face_offsets[0] != 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "mesh: face_offsets must start at 0");
    /* In 64 bits: an offset near 2^32 must not wrap round and pass. */
    for (uint32_t f = 0; f < m->face_count; f++) {
        if ((uint64_t)m->face_offsets[f + 1] < (uint64_t)m->face_offsets[f] + 3)
            return geo_fail(GEO_ERR_INVALID_DATA, "mesh: face %u has %lld corners (need at least 3)", f,
                            (long long)m->face_offsets[f + 1] - (long long)m->face_offsets[f]);
    }
    uint32_t ni = m->face_offsets[m->face_count];
    if ((ni && !m->indices) || (m->vertex_count && !m->positions))
        return geo_fail(GEO_ERR_INVALID_DATA, "mesh: index or position array missing");
    if (m->line_count && !m->line_offsets)
        return geo_fail(GEO_ERR_INVALID_DATA, "mesh: line_offsets missing");
    if (m->point_count && !m->point_indices)
        return geo_fail(GEO_ERR_INVALID_DATA, "mesh: point_indices missing");
    for (uint32_t i = 0; i < ni; i++)
        if (m->indices[i] >= m->vertex_count) {
            /* locate the face for the message */
            uint32_t lo = 0, hi = m->face_count;
            while (hi - lo > 1) {
                uint32_t mid = (lo + hi) / 2;
                if (m->face_offsets[mid] <= i)
                    lo = mid;
                else
                    hi = mid;
            }
            return geo_fail(GEO_ERR_INVALID_DATA, "mesh: face %u: vertex index %u out of range (%u vertices)",
                            lo, m->indices[i], m->vertex_count);
        }
    for (size_t i = 0; i < (size_t)m->vertex_count * 3; i++)
        if (!isfinite(m->positions[i]))
            return geo_fail(GEO_ERR_INVALID_DATA, "mesh: vertex %u has a non-finite coordinate",
                            (uint32_t)(i / 3));
    if (m->line_count && m->line_offsets[0] != 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "mesh: line_offsets must start at 0");
    for (uint32_t l = 0; l < m->line_count; l++)
        if (m->line_offsets[l + 1] < m->line_offsets[l])
            return geo_fail(GEO_ERR_INVALID_DATA, "mesh: line %u has a negative vertex count", l);
    for (uint32_t l = 0; l < m->line_count; l++)
        for (uint32_t i = m->line_offsets[l]; i < m->line_offsets[l + 1]; i++)
            if (m->line_indices[i] >= m->vertex_count)
                return geo_fail(GEO_ERR_INVALID_DATA, "mesh: line %u: vertex index %u out of range", l,
                                m->line_indices[i]);
    for (uint32_t p = 0; p < m->point_count; p++)
        if (m->point_indices[p] >= m->vertex_count)
            return geo_fail(GEO_ERR_INVALID_DATA, "mesh: point %u: vertex index %u out of range", p,
                            m->point_indices[p]);
    return GEO_OK;
}


/* ---- processing: shared machinery --------------------------------------
 *
 * Everything below runs in time linear in the corner count (plus inverse-
 * Ackermann union-find factors): edges are grouped by bucketing half-edges
 * on their smaller endpoint (a counting sort, then tiny per-bucket sorts),
 * vertex identity is found by hashing, and scratch arrays are a handful of
 * flat allocations per call, never one per vertex or face. */

/* Scratch arrays go through the mesh's allocator too, so an embedding
 * application sees every byte libgeo uses. */
static void *scratch_alloc(const geo_allocator *a, uint64_t count, size_t elem)
{
    size_t bytes = geo_array_bytes(count, elem);
    if (bytes == SIZE_MAX)
        return NULL;
    return geo_alloc(a, bytes);
}

static void scratch_free(const geo_allocator *a, void *p, uint64_t count, size_t elem)
{
    size_t bytes = geo_array_bytes(count, elem);
    geo_free(a, p, bytes ? bytes : 1); /* geo_alloc rounds 0 up to 1 */
}

static inline uint64_t hash_mix(uint64_t h)
{
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdULL;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ULL;
    h ^= h >> 33;
    return h;
}

static inline uint64_t hash_words(const uint32_t *w, unsigned n)
{
    uint64_t h = 0x243f6a8885a308d3ULL;
    for (unsigned i = 0; i < n; i++)
        h = (h ^ w[i]) * 0x9e3779b97f4a7c15ULL;
    return hash_mix(h);
}

/* Hash-table lookups over millions of vertices are bound by cache misses,
 * not arithmetic: the loops below hash a few vertices ahead and ask for
 * their slots early. A hint only; other compilers get a no-op. */
#if defined(__GNUC__)
#define GEO_PREFETCH(address) __builtin_prefetch(address)
#else
#define GEO_PREFETCH(address) ((void)(address))
#endif
enum { LOOKAHEAD = 16 };

/* Bits of a float for hashing and comparison, with -0 folded into +0 so
 * that generators producing sin(pi) = -0 still weld with +0. */
static inline uint32_t float_key(float f)
{
    uint32_t u;
    if (f == 0.0f)
        f = 0.0f;
    memcpy(&u, &f, sizeof u);
    return u;
}

/* Open-addressing hash set of element ids. Each slot holds (tag << 32 | id)
 * so most mismatches are rejected without touching the element; the table
 * doubles at half load, recomputing hashes through `rehash`. */
#define ID_EMPTY UINT64_MAX
typedef struct id_table {
    uint64_t *slots;
    size_t mask, used;
    const geo_allocator *allocator;
    uint64_t (*rehash)(const void *context, uint32_t id);
    const void *context;
} id_table;

static geo_status id_table_init(id_table *t, const geo_allocator *a, size_t expected,
                                uint64_t (*rehash)(const void *, uint32_t), const void *context)
{
    size_t cap = 256;
    while (cap / 2 < expected && cap < ((size_t)1 << 40))
        cap *= 2;
    t->slots = scratch_alloc(a, cap, sizeof(uint64_t));
    if (!t->slots)
        return geo_fail_oom();
    memset(t->slots, 0xff, cap * sizeof(uint64_t));
    t->mask = cap - 1;
    t->used = 0;
    t->allocator = a;
    t->rehash = rehash;
    t->context = context;
    return GEO_OK;
}

static void id_table_free(id_table *t)
{
    scratch_free(t->allocator, t->slots, t->mask + 1, sizeof(uint64_t));
    t->slots = NULL;
}

static geo_status id_table_grow(id_table *t)
{
    size_t cap = (t->mask + 1) * 2;
    uint64_t *slots = scratch_alloc(t->allocator, cap, sizeof(uint64_t));
    if (!slots)
        return geo_fail_oom();
    memset(slots, 0xff, cap * sizeof(uint64_t));
    for (size_t i = 0; i <= t->mask; i++) {
        uint64_t e = t->slots[i];
        if (e == ID_EMPTY)
            continue;
        uint64_t h = t->rehash(t->context, (uint32_t)e);
        size_t j = (size_t)h & (cap - 1);
        while (slots[j] != ID_EMPTY)
            j = (j + 1) & (cap - 1);
        slots[j] = e;
    }
    scratch_free(t->allocator, t->slots, t->mask + 1, sizeof(uint64_t));
    t->slots = slots;
    t->mask = cap - 1;
    return GEO_OK;
}

/* Stores `id` in the free slot `slot` found by a failed probe. */
static geo_status id_table_insert_at(id_table *t, size_t slot, uint64_t hash, uint32_t id)
{
    t->slots[slot] = (hash & 0xffffffff00000000ULL) | id;
    t->used++;
    if (t->used * 2 > t->mask + 1)
        return id_table_grow(t);
    return GEO_OK;
}

static inline uint32_t slot_id(uint64_t e) { return (uint32_t)e; }
static inline bool slot_tag_matches(uint64_t e, uint64_t hash)
{
    return (e >> 32) == (hash >> 32);
}

/* Union-find whose root is always the smallest element of its set, which
 * lets callers number sets in one ascending pass. Path halving keeps finds
 * near constant time. */
static inline uint32_t uf_find(uint32_t *parent, uint32_t x)
{
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

static inline void uf_union(uint32_t *parent, uint32_t a, uint32_t b)
{
    a = uf_find(parent, a);
    b = uf_find(parent, b);
    if (a < b)
        parent[b] = a;
    else if (b < a)
        parent[a] = b;
}

/* The corner after c in its face, so half-edge c runs from indices[c] to
 * indices[next(c)]. Triangle meshes compute it; polygon meshes keep a table.
 * (Every face has >= 3 corners, so 3 * face_count corners means all
 * triangles.) */
typedef struct corner_ring {
    uint32_t *next; /* NULL for triangle meshes */
    uint32_t corners;
} corner_ring;

static inline uint32_t ring_next(const corner_ring *r, uint32_t c)
{
    return r->next ? r->next[c] : (c % 3 == 2 ? c - 2 : c + 1);
}

static geo_status corner_ring_build(const geo_mesh *m, corner_ring *r)
{
    uint32_t ni = m->face_offsets[m->face_count];
    r->corners = ni;
    r->next = NULL;
    if (ni == (uint64_t)m->face_count * 3)
        return GEO_OK;
    r->next = scratch_alloc(m->allocator, ni, 4);
    if (!r->next)
        return geo_fail_oom();
    for (uint32_t f = 0; f < m->face_count; f++) {
        uint32_t b = m->face_offsets[f], e = m->face_offsets[f + 1];
        for (uint32_t c = b; c + 1 < e; c++)
            r->next[c] = c + 1;
        r->next[e - 1] = b;
    }
    return GEO_OK;
}

static void corner_ring_free(const geo_mesh *m, corner_ring *r)
{
    if (r->next)
        scratch_free(m->allocator, r->next, r->corners, 4);
    r->next = NULL;
}

/* Half-edges grouped by their smaller endpoint key: bucket u holds entries
 * (other endpoint << 32 | corner) sorted, so each run of equal "other"
 * endpoints is one undirected edge and its length the number of faces using
 * it. `key` maps vertices to the identity edges are built on (NULL: the
 * vertex index itself); half-edges whose endpoints share a key are skipped. */
typedef struct edge_buckets {
    uint32_t keys;
    uint32_t *offsets; /* keys + 1 */
    uint64_t *entries;
    uint32_t count;
} edge_buckets;

static int compare_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static void sort_u64(uint64_t *v, uint32_t n)
{
    if (n > 24) {
        qsort(v, n, sizeof *v, compare_u64);
        return;
    }
    for (uint32_t i = 1; i < n; i++) {
        uint64_t x = v[i];
        uint32_t j = i;
        while (j > 0 && v[j - 1] > x) {
            v[j] = v[j - 1];
            j--;
        }
        v[j] = x;
    }
}

static geo_status edge_buckets_build(const geo_mesh *m, const corner_ring *ring, const uint32_t *key,
                                     uint32_t keys, edge_buckets *eb)
{
    const geo_allocator *a = m->allocator;
    const uint32_t *idx = m->indices;
    uint32_t ni = m->face_offsets[m->face_count];
    memset(eb, 0, sizeof *eb);
    eb->keys = keys;
    eb->offsets = scratch_alloc(a, (uint64_t)keys + 1, 4);
    if (!eb->offsets)
        return geo_fail_oom();
    memset(eb->offsets, 0, ((size_t)keys + 1) * 4);
    for (uint32_t c = 0; c < ni; c++) {
        uint32_t u = idx[c], w = idx[ring_next(ring, c)];
        if (key) {
            u = key[u];
            w = key[w];
        }
        if (u != w)
            eb->offsets[(u < w ? u : w) + 1]++;
    }
    for (uint32_t k = 0; k < keys; k++)
        eb->offsets[k + 1] += eb->offsets[k];
    eb->count = eb->offsets[keys];
    eb->entries = scratch_alloc(a, eb->count, 8);
    if (!eb->entries) {
        scratch_free(a, eb->offsets, (uint64_t)keys + 1, 4);
        return geo_fail_oom();
    }
    /* Scatter with offsets[k] as a cursor; afterwards offsets[k] is the end
     * of bucket k, so shifting by one restores the starts. */
    for (uint32_t c = 0; c < ni; c++) {
        uint32_t u = idx[c], w = idx[ring_next(ring, c)];
        if (key) {
            u = key[u];
            w = key[w];
        }
        if (u == w)
            continue;
        uint32_t lo = u < w ? u : w, hi = u < w ? w : u;
        eb->entries[eb->offsets[lo]++] = ((uint64_t)hi << 32) | c;
    }
    memmove(eb->offsets + 1, eb->offsets, (size_t)keys * 4);
    eb->offsets[0] = 0;
    for (uint32_t k = 0; k < keys; k++)
        sort_u64(eb->entries + eb->offsets[k], eb->offsets[k + 1] - eb->offsets[k]);
    return GEO_OK;
}

static void edge_buckets_free(const geo_mesh *m, edge_buckets *eb)
{
    scratch_free(m->allocator, eb->offsets, (uint64_t)eb->keys + 1, 4);
    scratch_free(m->allocator, eb->entries, eb->count, 8);
    memset(eb, 0, sizeof *eb);
}

/* Vector area of a face times two: its direction is the face normal, its
 * length twice the area. Newell's method (sum over edges of
 * (y_i - y_j)(z_i + z_j), ...) is exact for planar polygons and a
 * least-squares normal for warped ones; for a triangle it reduces to one
 * cross product, computed directly so collinear corners give exactly zero.
 * Coordinates are taken relative to the first corner, in double, to avoid
 * cancellation far from the origin. */
static void face_vector_area(const float *pos, const uint32_t *c, uint32_t n, double out[3])
{
    const float *p0 = pos + (size_t)c[0] * 3;
    if (n == 3) {
        const float *p1 = pos + (size_t)c[1] * 3, *p2 = pos + (size_t)c[2] * 3;
        double ax = (double)p1[0] - p0[0], ay = (double)p1[1] - p0[1], az = (double)p1[2] - p0[2];
        double bx = (double)p2[0] - p0[0], by = (double)p2[1] - p0[1], bz = (double)p2[2] - p0[2];
        out[0] = ay * bz - az * by;
        out[1] = az * bx - ax * bz;
        out[2] = ax * by - ay * bx;
        return;
    }
    double nx = 0, ny = 0, nz = 0;
    double px = 0, py = 0, pz = 0; /* corner i relative to corner 0 */
    for (uint32_t i = 0; i < n; i++) {
        const float *q = pos + (size_t)c[i + 1 < n ? i + 1 : 0] * 3;
        double qx = (double)q[0] - p0[0], qy = (double)q[1] - p0[1], qz = (double)q[2] - p0[2];
        nx += (py - qy) * (pz + qz);
        ny += (pz - qz) * (px + qx);
        nz += (px - qx) * (py + qy);
        px = qx;
        py = qy;
        pz = qz;
    }
    out[0] = nx;
    out[1] = ny;
    out[2] = nz;
}

static int compare_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

static void sort_u32(uint32_t *v, uint32_t n)
{
    if (n > 24) {
        qsort(v, n, sizeof *v, compare_u32);
        return;
    }
    for (uint32_t i = 1; i < n; i++) {
        uint32_t x = v[i];
        uint32_t j = i;
        while (j > 0 && v[j - 1] > x) {
            v[j] = v[j - 1];
            j--;
        }
        v[j] = x;
    }
}

/* ---- validate ---------------------------------------------------------- */

static uint32_t face_sorted(const geo_mesh *m, uint32_t f, uint32_t *out)
{
    uint32_t n = geo_mesh_face_size(m, f);
    memcpy(out, geo_mesh_face(m, f), (size_t)n * 4);
    sort_u32(out, n);
    return n;
}

static uint32_t face_set_hash(const uint32_t *sorted, uint32_t n)
{
    uint64_t h = 0x452821e638d01377ULL ^ n;
    for (uint32_t i = 0; i < n; i++)
        h = (h ^ sorted[i]) * 0x9e3779b97f4a7c15ULL;
    return (uint32_t)(hash_mix(h) >> 32);
}

/* Degenerate faces (repeated corner or zero vector area) and faces with the
 * same sorted corner list as an earlier face. Duplicates share their
 * smallest vertex, so faces are bucketed on it (a counting sort whose
 * writes follow the mesh's own locality, unlike a global hash table whose
 * every probe is a cache miss) and each bucket is sorted by a hash of the
 * corner list; equal hashes are then compared in full. `offsets` (vertex
 * count + 1) and `spare` (spare_slots) are scratch memory the caller has
 * finished with. */
static geo_status count_degenerate_and_duplicate(const geo_mesh *m, geo_mesh_report *out, uint32_t *offsets,
                                                 uint64_t *spare, size_t spare_slots)
{
    const geo_allocator *a = m->allocator;
    const uint32_t nv = m->vertex_count, nf = m->face_count;
    uint32_t max_n = 3;
    for (uint32_t f = 0; f < nf; f++)
        if (geo_mesh_face_size(m, f) > max_n)
            max_n = geo_mesh_face_size(m, f);
    uint32_t *sorted = scratch_alloc(a, (uint64_t)max_n * 2, 4);
    uint64_t *entries = spare_slots >= nf ? spare : scratch_alloc(a, nf, 8);
    if (!sorted || !entries) {
        scratch_free(a, sorted, (uint64_t)max_n * 2, 4);
        if (entries != spare)
            scratch_free(a, entries, nf, 8);
        return geo_fail_oom();
    }
    uint32_t *other = sorted + max_n;

    memset(offsets, 0, ((size_t)nv + 1) * 4);
    for (uint32_t f = 0; f < nf; f++) {
        uint32_t n = face_sorted(m, f, sorted);
        bool repeated = false;
        for (uint32_t i = 0; i + 1 < n; i++)
            repeated |= sorted[i] == sorted[i + 1];
        double area[3];
        face_vector_area(m->positions, geo_mesh_face(m, f), n, area);
        if (repeated || (area[0] == 0 && area[1] == 0 && area[2] == 0))
            out->degenerate_faces++;
        offsets[sorted[0] + 1]++;
    }
    for (uint32_t v = 0; v < nv; v++)
        offsets[v + 1] += offsets[v];
    for (uint32_t f = 0; f < nf; f++) {
        uint32_t n = face_sorted(m, f, sorted);
        entries[offsets[sorted[0]]++] = ((uint64_t)face_set_hash(sorted, n) << 32) | f;
    }
    memmove(offsets + 1, offsets, (size_t)nv * 4);
    offsets[0] = 0;

    for (uint32_t v = 0; v < nv; v++) {
        uint32_t b = offsets[v], e = offsets[v + 1];
        if (e - b < 2)
            continue;
        sort_u64(entries + b, e - b);
        while (b < e) {
            uint32_t run = b + 1;
            while (run < e && (entries[run] >> 32) == (entries[b] >> 32))
                run++;
            /* Within a run faces ascend, so "an earlier face" is an earlier entry. */
            for (uint32_t i = b + 1; i < run; i++) {
                uint32_t f = (uint32_t)entries[i];
                uint32_t n = face_sorted(m, f, sorted);
                for (uint32_t j = b; j < i; j++) {
                    uint32_t g = (uint32_t)entries[j];
                    if (geo_mesh_face_size(m, g) == n && (face_sorted(m, g, other), 1) &&
                        memcmp(sorted, other, (size_t)n * 4) == 0) {
                        out->duplicate_faces++;
                        break;
                    }
                }
            }
            b = run;
        }
    }
    scratch_free(a, sorted, (uint64_t)max_n * 2, 4);
    if (entries != spare)
        scratch_free(a, entries, nf, 8);
    return GEO_OK;
}

geo_status geo_mesh_validate(const geo_mesh *m, geo_mesh_report *out)
{
    memset(out, 0, sizeof *out);
    geo_status s = geo_mesh_check(m);
    if (s)
        return s;
    const geo_allocator *a = m->allocator;
    const uint32_t nv = m->vertex_count, nf = m->face_count, ni = m->face_offsets[nf];
    const uint32_t *idx = m->indices;
    out->vertices = nv;
    out->faces = nf;

    corner_ring ring;
    s = corner_ring_build(m, &ring);
    if (s)
        return s;
    uint32_t *fan = scratch_alloc(a, ni, 4);           /* union-find over corners */
    uint32_t *component = NULL;                        /* union-find over vertices */
    bool component_in_fan = false;
    uint8_t *fans_at = scratch_alloc(a, nv, 1);        /* 0, 1 or "2 or more" */
    edge_buckets eb = {0, NULL, NULL, 0};
    if (!fan || !fans_at)
        s = geo_fail_oom();
    if (!s)
        s = edge_buckets_build(m, &ring, NULL, nv, &eb);
    if (s)
        goto done;

    /* Edges. Two faces sharing an edge join their corners at both endpoints
     * into one fan; a vertex whose corners end up in several fans is a
     * non-manifold ("bow-tie") vertex. Edges used by 3+ faces join nothing,
     * so their endpoints are non-manifold too. */
    for (uint32_t c = 0; c < ni; c++)
        fan[c] = c;
    for (uint32_t u = 0; u < nv; u++) {
        uint32_t b = eb.offsets[u], e = eb.offsets[u + 1];
        while (b < e) {
            uint32_t run = b + 1;
            while (run < e && (eb.entries[run] >> 32) == (eb.entries[b] >> 32))
                run++;
            uint32_t uses = run - b;
            out->edges++;
            if (uses == 1) {
                out->boundary_edges++;
            } else if (uses == 2) {
                uint32_t c1 = (uint32_t)eb.entries[b], c2 = (uint32_t)eb.entries[b + 1];
                bool forward1 = idx[c1] == u, forward2 = idx[c2] == u;
                if (forward1 == forward2) {
                    out->inconsistent_edges++;
                    uf_union(fan, c1, c2);
                    uf_union(fan, ring_next(&ring, c1), ring_next(&ring, c2));
                } else {
                    uf_union(fan, c1, ring_next(&ring, c2));
                    uf_union(fan, ring_next(&ring, c1), c2);
                }
            } else {
                out->nonmanifold_edges++;
            }
            b = run;
        }
    }
    memset(fans_at, 0, nv);
    for (uint32_t c = 0; c < ni; c++)
        if (fan[c] == c && fans_at[idx[c]] < 2)
            fans_at[idx[c]]++;
    uint32_t referenced = 0;
    for (uint32_t v = 0; v < nv; v++) {
        referenced += fans_at[v] != 0;
        out->nonmanifold_vertices += fans_at[v] > 1;
    }
    out->unreferenced_vertices = nv - referenced;

    /* Components: faces connected through shared vertices. The corner
     * union-find is done with, so its memory serves when large enough. */
    if (ni >= nv) {
        component = fan;
        component_in_fan = true;
    } else if (!(component = scratch_alloc(a, nv, 4))) {
        s = geo_fail_oom();
        goto done;
    }
    for (uint32_t v = 0; v < nv; v++)
        component[v] = v;
    for (uint32_t f = 0; f < nf; f++) {
        uint32_t b = m->face_offsets[f], e = m->face_offsets[f + 1];
        for (uint32_t c = b + 1; c < e; c++)
            uf_union(component, idx[b], idx[c]);
    }
    for (uint32_t v = 0; v < nv; v++)
        out->components += fans_at[v] != 0 && component[v] == v;

    s = count_degenerate_and_duplicate(m, out, eb.offsets, eb.entries, eb.count);
    if (s)
        goto done;
    out->euler = (int64_t)referenced - (int64_t)out->edges + (int64_t)nf;
    out->closed = out->boundary_edges == 0 && out->nonmanifold_edges == 0;
    out->manifold = out->nonmanifold_edges == 0 && out->nonmanifold_vertices == 0;
    out->oriented = out->inconsistent_edges == 0;
done:
    edge_buckets_free(m, &eb);
    corner_ring_free(m, &ring);
    scratch_free(a, fan, ni, 4);
    if (!component_in_fan)
        scratch_free(a, component, nv, 4);
    scratch_free(a, fans_at, nv, 1);
    if (s) {
        uint32_t v = out->vertices, f = out->faces;
        memset(out, 0, sizeof *out);
        out->vertices = v;
        out->faces = f;
    }
    return s;
}

/* ---- triangulate ------------------------------------------------------- */

geo_status geo_mesh_triangulate_fan(geo_mesh *m)
{
    geo_status s = geo_mesh_check(m);
    if (s)
        return s;
    if (geo_mesh_is_triangles(m))
        return GEO_OK;
    const geo_allocator *a = m->allocator;
    const uint32_t nf = m->face_count;
    uint64_t nt = geo_mesh_triangle_count(m);
    if (nt * 3 > UINT32_MAX)
        return geo_fail(GEO_ERR_LIMIT, "triangulate: %llu triangles exceed the 32-bit index limit",
                        (unsigned long long)nt);
    uint32_t t = (uint32_t)nt;
    uint32_t *indices = geo_alloc(a, (size_t)t * 12);
    uint32_t *offsets = geo_alloc(a, ((size_t)t + 1) * 4);
    uint32_t *materials = m->face_materials ? geo_alloc(a, (size_t)t * 4) : NULL;
    uint32_t *smoothing = m->face_smoothing ? geo_alloc(a, (size_t)t * 4) : NULL;
    uint32_t *first_triangle = m->group_count ? scratch_alloc(a, (uint64_t)nf + 1, 4) : NULL;
    if (!indices || !offsets || (m->face_materials && !materials) || (m->face_smoothing && !smoothing) ||
        (m->group_count && !first_triangle)) {
        geo_free(a, indices, (size_t)t * 12);
        geo_free(a, offsets, ((size_t)t + 1) * 4);
        geo_free(a, materials, (size_t)t * 4);
        geo_free(a, smoothing, (size_t)t * 4);
        scratch_free(a, first_triangle, (uint64_t)nf + 1, 4);
        return geo_fail_oom();
    }
    /* §4.13: polygon v1..vn becomes triangles (v1, v_i+1, v_i+2). */
    uint32_t out = 0;
    for (uint32_t f = 0; f < nf; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t n = geo_mesh_face_size(m, f);
        if (first_triangle)
            first_triangle[f] = out;
        for (uint32_t i = 1; i + 1 < n; i++, out++) {
            indices[(size_t)out * 3 + 0] = c[0];
            indices[(size_t)out * 3 + 1] = c[i];
            indices[(size_t)out * 3 + 2] = c[i + 1];
            offsets[out] = out * 3;
            if (materials)
                materials[out] = m->face_materials[f];
            if (smoothing)
                smoothing[out] = m->face_smoothing[f];
        }
    }
    offsets[t] = t * 3;
    if (first_triangle) {
        first_triangle[nf] = t;
        for (uint32_t g = 0; g < m->group_count; g++) {
            geo_group *gr = &m->groups[g];
            uint32_t b = gr->first_face < nf ? gr->first_face : nf;
            uint64_t end = (uint64_t)gr->first_face + gr->face_count;
            uint32_t e = end < nf ? (uint32_t)end : nf;
            gr->first_face = first_triangle[b];
            gr->face_count = first_triangle[e] - first_triangle[b];
        }
        scratch_free(a, first_triangle, (uint64_t)nf + 1, 4);
    }
    geo_free(a, m->indices, (size_t)m->index_capacity * 4);
    geo_free(a, m->face_offsets, ((size_t)m->face_capacity + 1) * 4);
    geo_free(a, m->face_materials, (size_t)m->face_capacity * 4);
    geo_free(a, m->face_smoothing, (size_t)m->face_capacity * 4);
    m->indices = indices;
    m->face_offsets = offsets;
    m->face_materials = materials;
    m->face_smoothing = smoothing;
    m->face_count = t;
    m->face_capacity = t;
    m->index_capacity = t * 3;
    return GEO_OK;
}

/* ---- vertex compaction shared by weld and remove_unreferenced ----------- */

/* Moves every kept vertex to its new slot. Kept vertices are those whose
 * remap value equals the running count of kept vertices before them (new
 * indices are handed out in ascending order); the rest map onto an earlier
 * vertex or to UINT32_MAX. Moving only ever goes downwards, so it is in
 * place. */
static void compact_vertices(geo_mesh *m, const uint32_t *remap)
{
    uint32_t kept = 0;
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        if (remap[v] != kept)
            continue;
        if (kept != v) {
            memcpy(m->positions + (size_t)kept * 3, m->positions + (size_t)v * 3, 12);
            if (m->normals)
                memcpy(m->normals + (size_t)kept * 3, m->normals + (size_t)v * 3, 12);
            if (m->uvs)
                memcpy(m->uvs + (size_t)kept * 2, m->uvs + (size_t)v * 2, 8);
            if (m->colors)
                memcpy(m->colors + (size_t)kept * 4, m->colors + (size_t)v * 4, 16);
            if (m->vertex_origin)
                m->vertex_origin[kept] = m->vertex_origin[v];
        }
        kept++;
    }
    m->vertex_count = kept;
}

/* Rewrites lines and points through remap; consecutive repeats in a line are
 * merged and lines left with fewer than two vertices disappear. */
static void remap_lines_and_points(geo_mesh *m, const uint32_t *remap)
{
    uint32_t out_lines = 0, w = 0;
    for (uint32_t l = 0; l < m->line_count; l++) {
        uint32_t b = m->line_offsets[l], e = m->line_offsets[l + 1], start = w;
        for (uint32_t i = b; i < e; i++) {
            uint32_t v = remap[m->line_indices[i]];
            if (w == start || m->line_indices[w - 1] != v)
                m->line_indices[w++] = v;
        }
        if (w - start < 2) {
            w = start;
            continue;
        }
        m->line_offsets[out_lines] = start;
        m->line_offsets[++out_lines] = w;
    }
    m->line_count = out_lines;
    if (m->line_offsets && out_lines == 0)
        m->line_offsets[0] = 0;
    for (uint32_t p = 0; p < m->point_count; p++)
        m->point_indices[p] = remap[m->point_indices[p]];
}

/* Rewrites face corners through remap. Unless keep_degenerate, repeated
 * consecutive corners (cyclically) are merged, and faces left with fewer
 * than three corners are removed together with their material and
 * smoothing entries; group ranges shrink accordingly. Returns the number of
 * faces removed, or UINT32_MAX when scratch memory ran out. */
static uint32_t remap_faces(geo_mesh *m, const uint32_t *remap, bool keep_degenerate)
{
    const uint32_t nf = m->face_count;
    uint32_t *idx = m->indices;
    if (keep_degenerate) {
        for (uint32_t i = 0; i < m->face_offsets[nf]; i++)
            idx[i] = remap[idx[i]];
        return 0;
    }
    uint32_t *kept_before = m->group_count ? scratch_alloc(m->allocator, (uint64_t)nf + 1, 4) : NULL;
    if (m->group_count && !kept_before)
        return UINT32_MAX;
    uint32_t out = 0, w = 0, b = 0;
    for (uint32_t f = 0; f < nf; f++) {
        uint32_t e = m->face_offsets[f + 1], start = w;
        if (kept_before)
            kept_before[f] = out;
        for (uint32_t i = b; i < e; i++) {
            uint32_t v = remap[idx[i]];
            if (w == start || idx[w - 1] != v)
                idx[w++] = v;
        }
        while (w - start > 1 && idx[w - 1] == idx[start])
            w--;
        b = e;
        if (w - start < 3) {
            w = start;
            continue;
        }
        if (m->face_materials)
            m->face_materials[out] = m->face_materials[f];
        if (m->face_smoothing)
            m->face_smoothing[out] = m->face_smoothing[f];
        m->face_offsets[++out] = w;
    }
    m->face_count = out;
    if (kept_before) {
        kept_before[nf] = out;
        for (uint32_t g = 0; g < m->group_count; g++) {
            geo_group *gr = &m->groups[g];
            uint32_t gb = gr->first_face < nf ? gr->first_face : nf;
            uint64_t end = (uint64_t)gr->first_face + gr->face_count;
            uint32_t ge = end < nf ? (uint32_t)end : nf;
            gr->first_face = kept_before[gb];
            gr->face_count = kept_before[ge] - kept_before[gb];
        }
        scratch_free(m->allocator, kept_before, (uint64_t)nf + 1, 4);
    }
    return nf - out;
}

/* ---- weld -------------------------------------------------------------- */

geo_weld_options geo_weld_options_default(void)
{
    geo_weld_options o;
    memset(&o, 0, sizeof o);
    return o;
}

/* The words a vertex is compared on: position, then (unless positions_only)
 * normal, uv and colour, each float with -0 folded into +0. */
typedef struct weld_context {
    const geo_mesh *mesh;
    bool positions_only;
    /* epsilon mode: 1 / (2 epsilon) */
    double inverse_cell;
} weld_context;

static unsigned vertex_words(const weld_context *w, uint32_t v, uint32_t *out)
{
    const geo_mesh *m = w->mesh;
    unsigned n = 0;
    for (int k = 0; k < 3; k++)
        out[n++] = float_key(m->positions[(size_t)v * 3 + k]);
    if (w->positions_only)
        return n;
    if (m->normals)
        for (int k = 0; k < 3; k++)
            out[n++] = float_key(m->normals[(size_t)v * 3 + k]);
    if (m->uvs)
        for (int k = 0; k < 2; k++)
            out[n++] = float_key(m->uvs[(size_t)v * 2 + k]);
    if (m->colors)
        for (int k = 0; k < 4; k++)
            out[n++] = float_key(m->colors[(size_t)v * 4 + k]);
    return n;
}

static uint64_t vertex_rehash(const void *context, uint32_t v)
{
    uint32_t words[12];
    unsigned n = vertex_words(context, v, words);
    return hash_words(words, n);
}

/* Exact weld: a hash set of first occurrences. remap[v] receives the new
 * index and *unique the number of distinct vertices. */
static geo_status weld_exact(const weld_context *w, uint32_t *remap, uint32_t *unique)
{
    const geo_mesh *m = w->mesh;
    id_table table;
    geo_status s = id_table_init(&table, m->allocator, m->vertex_count / 4, vertex_rehash, w);
    if (s)
        return s;
    uint32_t count = 0;
    const uint32_t nv = m->vertex_count;
    uint64_t ahead[LOOKAHEAD];
    for (uint32_t v = 0; v < LOOKAHEAD && v < nv; v++)
        ahead[v] = vertex_rehash(w, v);
    for (uint32_t v = 0; v < nv && !s; v++) {
        uint32_t words[12], other[12];
        unsigned n = vertex_words(w, v, words);
        uint64_t h = ahead[v % LOOKAHEAD];
        if (v + LOOKAHEAD < nv) {
            uint64_t later = vertex_rehash(w, v + LOOKAHEAD);
            ahead[v % LOOKAHEAD] = later;
            GEO_PREFETCH(&table.slots[(size_t)later & table.mask]);
        }
        size_t i = (size_t)h & table.mask;
        uint32_t found = UINT32_MAX;
        for (; table.slots[i] != ID_EMPTY; i = (i + 1) & table.mask) {
            uint64_t e = table.slots[i];
            if (!slot_tag_matches(e, h))
                continue;
            vertex_words(w, slot_id(e), other);
            if (memcmp(words, other, n * 4) == 0) {
                found = slot_id(e);
                break;
            }
        }
        if (found != UINT32_MAX) {
            remap[v] = remap[found];
        } else {
            remap[v] = count++;
            s = id_table_insert_at(&table, i, h, v);
        }
    }
    id_table_free(&table);
    *unique = count;
    return s;
}

/* Epsilon weld on a uniform grid of cells 2*epsilon wide. Vertices are taken
 * in order; each one joins the nearest earlier representative within
 * epsilon in its own cell, else the nearest within epsilon in the
 * neighbouring cells, or becomes a representative itself. A point within
 * epsilon of p lies in p's cell or, per axis, in the neighbour on the side
 * of the cell p is nearer to, so at most 8 cells are searched. Representatives are pairwise more
 * than epsilon apart (when attributes agree), which bounds how many share a
 * cell and keeps the whole pass linear. Cells are a hash table keyed by the
 * integer cell coordinates, each holding a chain of its representatives. */
typedef struct grid_cell { int64_t c[3]; } grid_cell;

static inline int64_t grid_coordinate(double t)
{
    const double limit = 4611686018427387904.0; /* 2^62: room for +-1 */
    double f = floor(t);
    if (f > limit)
        f = limit;
    if (f < -limit)
        f = -limit;
    return (int64_t)f;
}

static inline grid_cell grid_cell_of(const weld_context *w, uint32_t v)
{
    grid_cell g;
    for (int k = 0; k < 3; k++)
        g.c[k] = grid_coordinate((double)w->mesh->positions[(size_t)v * 3 + k] * w->inverse_cell);
    return g;
}

static inline uint64_t grid_hash(grid_cell g)
{
    return hash_mix((uint64_t)g.c[0] * 0x9e3779b97f4a7c15ULL ^ (uint64_t)g.c[1] * 0xc2b2ae3d27d4eb4fULL ^
                    (uint64_t)g.c[2] * 0x165667b19e3779f9ULL);
}

static uint64_t grid_rehash(const void *context, uint32_t v)
{
    return grid_hash(grid_cell_of(context, v));
}

static bool attributes_within(const geo_mesh *m, uint32_t a, uint32_t b, float eps)
{
    if (m->normals)
        for (int k = 0; k < 3; k++)
            if (!(fabsf(m->normals[(size_t)a * 3 + k] - m->normals[(size_t)b * 3 + k]) <= eps))
                return false;
    if (m->uvs)
        for (int k = 0; k < 2; k++)
            if (!(fabsf(m->uvs[(size_t)a * 2 + k] - m->uvs[(size_t)b * 2 + k]) <= eps))
                return false;
    if (m->colors)
        for (int k = 0; k < 4; k++)
            if (!(fabsf(m->colors[(size_t)a * 4 + k] - m->colors[(size_t)b * 4 + k]) <= eps))
                return false;
    return true;
}

static geo_status weld_epsilon(const weld_context *w, float eps, uint32_t *remap, uint32_t *unique)
{
    const geo_mesh *m = w->mesh;
    const geo_allocator *a = m->allocator;
    uint32_t *chain = scratch_alloc(a, m->vertex_count, 4); /* next representative in the cell */
    if (!chain)
        return geo_fail_oom();
    id_table table;
    geo_status s = id_table_init(&table, a, m->vertex_count / 4, grid_rehash, w);
    if (s) {
        scratch_free(a, chain, m->vertex_count, 4);
        return s;
    }
    const double eps2 = (double)eps * eps;
    uint32_t count = 0;
    for (uint32_t v = 0; v < m->vertex_count && !s; v++) {
        if (v + LOOKAHEAD < m->vertex_count)
            GEO_PREFETCH(&table.slots[(size_t)grid_rehash(w, v + LOOKAHEAD) & table.mask]);
        const float *p = m->positions + (size_t)v * 3;
        grid_cell home;
        int64_t side[3];
        for (int k = 0; k < 3; k++) {
            double t = (double)p[k] * w->inverse_cell;
            home.c[k] = grid_coordinate(t);
            side[k] = t - floor(t) < 0.5 ? -1 : 1;
        }
        uint32_t best = UINT32_MAX;
        double best_d2 = INFINITY;
        size_t home_slot = 0;
        for (int n = 0; n < 8; n++) {
            grid_cell g = home;
            for (int k = 0; k < 3; k++)
                if (n & (1 << k))
                    g.c[k] += side[k];
            uint64_t h = grid_hash(g);
            size_t i = (size_t)h & table.mask;
            for (; table.slots[i] != ID_EMPTY; i = (i + 1) & table.mask) {
                uint64_t e = table.slots[i];
                if (!slot_tag_matches(e, h))
                    continue;
                grid_cell o = grid_cell_of(w, slot_id(e));
                if (o.c[0] != g.c[0] || o.c[1] != g.c[1] || o.c[2] != g.c[2])
                    continue;
                for (uint32_t r = slot_id(e); r != UINT32_MAX; r = chain[r]) {
                    const float *q = m->positions + (size_t)r * 3;
                    double d2 = 0;
                    for (int k = 0; k < 3; k++)
                        d2 += ((double)p[k] - q[k]) * ((double)p[k] - q[k]);
                    if (d2 > eps2 || (d2 == best_d2 && r > best) || d2 > best_d2)
                        continue;
                    if (!w->positions_only && !attributes_within(m, v, r, eps))
                        continue;
                    best = r;
                    best_d2 = d2;
                }
                break;
            }
            if (n == 0) {
                home_slot = i;
                if (best != UINT32_MAX)
                    break; /* the usual case: a representative in its own cell */
            }
        }
        if (best != UINT32_MAX) {
            remap[v] = remap[best];
            continue;
        }
        remap[v] = count++;
        uint64_t e = table.slots[home_slot];
        if (e != ID_EMPTY) {
            /* Append after the cell's head so earlier representatives come first. */
            chain[v] = chain[slot_id(e)];
            chain[slot_id(e)] = v;
        } else {
            chain[v] = UINT32_MAX;
            s = id_table_insert_at(&table, home_slot, grid_hash(home), v);
        }
    }
    id_table_free(&table);
    scratch_free(a, chain, m->vertex_count, 4);
    *unique = count;
    return s;
}

geo_status geo_mesh_weld(geo_mesh *m, const geo_weld_options *options, uint32_t *remap,
                         geo_weld_stats *stats)
{
    geo_weld_options o = options ? *options : geo_weld_options_default();
    if (stats)
        memset(stats, 0, sizeof *stats);
    if (!(o.epsilon >= 0.0f) || !isfinite(o.epsilon))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "weld: epsilon must be finite and >= 0, got %g",
                        (double)o.epsilon);
    geo_status s = geo_mesh_check(m);
    if (s)
        return s;
    const uint32_t nv = m->vertex_count;
    uint32_t *map = remap ? remap : scratch_alloc(m->allocator, nv, 4);
    if (!map)
        return geo_fail_oom();
    weld_context w = {m, o.positions_only, o.epsilon > 0 ? 0.5 / o.epsilon : 0};
    uint32_t unique = 0;
    /* An epsilon below the float spacing of the coordinates cannot merge
     * distinct positions, and its grid cells would overflow 64-bit
     * coordinates; then the exact weld gives the same answer. */
    bool exact = o.epsilon == 0.0f;
    if (!exact) {
        float largest = 0;
        for (size_t i = 0; i < (size_t)nv * 3; i++)
            largest = fmaxf(largest, fabsf(m->positions[i]));
        exact = (double)largest * w.inverse_cell >= 2305843009213693952.0; /* 2^61 */
    }
    if (exact)
        s = weld_exact(&w, map, &unique);
    else
        s = weld_epsilon(&w, o.epsilon, map, &unique);
    uint32_t dropped = 0;
    if (!s) {
        compact_vertices(m, map);
        dropped = remap_faces(m, map, o.keep_degenerate);
        if (dropped == UINT32_MAX) {
            /* Only the group bookkeeping failed to allocate; the faces are
             * still intact but unmapped, so map them without dropping. */
            remap_faces(m, map, true);
            dropped = 0;
            s = geo_fail_oom();
        }
        remap_lines_and_points(m, map);
    }
    if (!remap)
        scratch_free(m->allocator, map, nv, 4);
    if (stats) {
        stats->vertices_before = nv;
        stats->vertices_after = m->vertex_count;
        stats->faces_dropped = dropped;
    }
    return s;
}

/* ---- remove unreferenced ----------------------------------------------- */

geo_status geo_mesh_remove_unreferenced(geo_mesh *m, uint32_t *remap)
{
    geo_status s = geo_mesh_check(m);
    if (s)
        return s;
    const uint32_t nv = m->vertex_count;
    uint32_t *map = remap ? remap : scratch_alloc(m->allocator, nv, 4);
    if (!map)
        return geo_fail_oom();
    /* Mark with 0, then number the marked vertices in order; the rest keep
     * UINT32_MAX (which is also what `remap` reports for removed vertices). */
    memset(map, 0xff, (size_t)nv * 4);
    for (uint32_t i = 0; i < m->face_offsets[m->face_count]; i++)
        map[m->indices[i]] = 0;
    if (m->line_count)
        for (uint32_t i = 0; i < m->line_offsets[m->line_count]; i++)
            map[m->line_indices[i]] = 0;
    for (uint32_t p = 0; p < m->point_count; p++)
        map[m->point_indices[p]] = 0;
    uint32_t kept = 0;
    for (uint32_t v = 0; v < nv; v++)
        if (map[v] == 0)
            map[v] = kept++;
    compact_vertices(m, map);
    for (uint32_t i = 0; i < m->face_offsets[m->face_count]; i++)
        m->indices[i] = map[m->indices[i]];
    if (m->line_count)
        for (uint32_t i = 0; i < m->line_offsets[m->line_count]; i++)
            m->line_indices[i] = map[m->line_indices[i]];
    for (uint32_t p = 0; p < m->point_count; p++)
        m->point_indices[p] = map[m->point_indices[p]];
    if (!remap)
        scratch_free(m->allocator, map, nv, 4);
    return GEO_OK;
}

/* ---- normals ----------------------------------------------------------- */

geo_normal_options geo_normal_options_default(void)
{
    geo_normal_options o;
    memset(&o, 0, sizeof o);
    return o;
}

void geo_mesh_face_normals(const geo_mesh *m, float *out)
{
    for (uint32_t f = 0; f < m->face_count; f++) {
        double n[3];
        face_vector_area(m->positions, geo_mesh_face(m, f), geo_mesh_face_size(m, f), n);
        double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int k = 0; k < 3; k++)
            out[(size_t)f * 3 + k] = len > 0 ? (float)(n[k] / len) : 0.0f;
    }
}

/* For each vertex, the first vertex with the same position (by value, so
 * -0 == +0). Normals are shared through positions rather than indices:
 * vertices split only for a uv or colour seam must still shade alike. */
static uint64_t position_rehash(const void *context, uint32_t v)
{
    const float *p = (const float *)context + (size_t)v * 3;
    uint32_t w[3] = {float_key(p[0]), float_key(p[1]), float_key(p[2])};
    return hash_words(w, 3);
}

static geo_status position_representatives(const geo_mesh *m, uint32_t *rep)
{
    id_table table;
    geo_status s = id_table_init(&table, m->allocator, m->vertex_count, position_rehash, m->positions);
    if (s)
        return s;
    for (uint32_t v = 0; v < m->vertex_count && !s; v++) {
        if (v + LOOKAHEAD < m->vertex_count)
            GEO_PREFETCH(&table.slots[(size_t)position_rehash(m->positions, v + LOOKAHEAD) & table.mask]);
        const float *p = m->positions + (size_t)v * 3;
        uint32_t w[3] = {float_key(p[0]), float_key(p[1]), float_key(p[2])};
        uint64_t h = hash_words(w, 3);
        size_t i = (size_t)h & table.mask;
        uint32_t found = UINT32_MAX;
        for (; table.slots[i] != ID_EMPTY; i = (i + 1) & table.mask) {
            uint64_t e = table.slots[i];
            if (!slot_tag_matches(e, h))
                continue;
            const float *q = m->positions + (size_t)slot_id(e) * 3;
            if (q[0] == p[0] && q[1] == p[1] && q[2] == p[2]) {
                found = slot_id(e);
                break;
            }
        }
        if (found != UINT32_MAX) {
            rep[v] = found;
        } else {
            rep[v] = v;
            s = id_table_insert_at(&table, i, h, v);
        }
    }
    id_table_free(&table);
    return s;
}

/* Per face: unit normal and area. */
typedef struct face_frame {
    float n[3];
    float area;
} face_frame;

static inline void face_frame_of(const geo_mesh *m, uint32_t f, face_frame *out)
{
    double n[3];
    face_vector_area(m->positions, geo_mesh_face(m, f), geo_mesh_face_size(m, f), n);
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; k++)
        out->n[k] = len > 0 ? (float)(n[k] / len) : 0.0f;
    out->area = (float)(0.5 * len);
}

/* Weight of the face's normal at corner i: its area, the corner angle
 * (Thürmer and Wüthrich's "mean weighted by angle", which does not depend on
 * how the surface is tessellated around the vertex) or 1. */
static float corner_weight(const geo_mesh *m, geo_normal_weight weight, const face_frame *fr,
                           const uint32_t *c, uint32_t n, uint32_t i)
{
    if (weight == GEO_NORMAL_WEIGHT_AREA)
        return fr->area;
    if (weight == GEO_NORMAL_WEIGHT_UNIFORM)
        return 1.0f;
    const float *p = m->positions;
    geo_vec3 v = geo_v3_load(p + (size_t)c[i] * 3);
    geo_vec3 a = geo_v3_sub(geo_v3_load(p + (size_t)c[i ? i - 1 : n - 1] * 3), v);
    geo_vec3 b = geo_v3_sub(geo_v3_load(p + (size_t)c[i + 1 < n ? i + 1 : 0] * 3), v);
    /* atan2 of |a x b| and a.b stays accurate for angles near 0 and pi. */
    return atan2f(geo_v3_length(geo_v3_cross(a, b)), geo_v3_dot(a, b));
}

static inline bool vec_is_zero(const float *v) { return v[0] == 0 && v[1] == 0 && v[2] == 0; }

static void store_unit(float *dst, const float *v)
{
    geo_vec3 n = geo_v3_normalize(geo_v3_load(v));
    geo_v3_store(n, dst);
}

/* Smooth normals shared by all vertices at one position. */
static geo_status normals_smooth(geo_mesh *m, geo_normal_weight weight, const uint32_t *rep)
{
    float *acc = m->normals;
    memset(acc, 0, (size_t)m->vertex_count * 12);
    for (uint32_t f = 0; f < m->face_count; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t n = geo_mesh_face_size(m, f);
        face_frame frame;
        face_frame_of(m, f, &frame);
        for (uint32_t i = 0; i < n; i++) {
            float w = corner_weight(m, weight, &frame, c, n, i);
            float *d = acc + (size_t)rep[c[i]] * 3;
            d[0] += w * frame.n[0];
            d[1] += w * frame.n[1];
            d[2] += w * frame.n[2];
        }
    }
    for (uint32_t v = 0; v < m->vertex_count; v++)
        if (rep[v] == v)
            store_unit(acc + (size_t)v * 3, acc + (size_t)v * 3);
    for (uint32_t v = 0; v < m->vertex_count; v++)
        if (rep[v] != v)
            memcpy(acc + (size_t)v * 3, acc + (size_t)rep[v] * 3, 12);
    return GEO_OK;
}

/* Normals with creases. Around each position the corners of its faces are
 * joined across every edge shared by exactly two faces whose normals are at
 * most the crease angle apart (a union-find over corners); each resulting
 * cluster of corners is one smooth sheet and gets one normal. A vertex whose
 * corners fall into several clusters is split, one copy per cluster, so both
 * sides of a crease stay sharp. Fans that touch only at the vertex (a
 * bow-tie) or across a non-manifold edge are separate sheets and get their
 * own copies too. Corners of degenerate faces (no normal) join the vertex's
 * first real cluster rather than getting a zero normal. */
static geo_status normals_creased(geo_mesh *m, geo_normal_weight weight, const face_frame *frames,
                                  const uint32_t *rep, float crease_degrees)
{
    const geo_allocator *a = m->allocator;
    const uint32_t nv = m->vertex_count, nf = m->face_count, ni = m->face_offsets[nf];
    uint32_t *idx = m->indices;
    const bool triangles = ni == (uint64_t)nf * 3;
    const float cos_crease = cosf(crease_degrees * (float)(3.14159265358979323846 / 180.0));
    geo_status s = GEO_OK;
    corner_ring ring = {NULL, ni};
    s = corner_ring_build(m, &ring);
    if (s)
        return s;
    uint32_t *cluster = scratch_alloc(a, ni, 4);
    uint32_t *corner_face = triangles ? NULL : scratch_alloc(a, ni, 4);
    uint32_t *vertex_start = NULL, *vertex_corners = NULL;
    float *acc = NULL;
    uint32_t *stamp = NULL, *assign = NULL, clusters = 0;
    void *block = NULL; /* vertex_corners, acc, stamp, assign */
    size_t block_bytes = 0;
    edge_buckets eb = {0, NULL, NULL, 0};
    if (!cluster || (!triangles && !corner_face)) {
        s = geo_fail_oom();
        goto done;
    }
    if (!triangles)
        for (uint32_t f = 0; f < nf; f++)
            for (uint32_t c = m->face_offsets[f]; c < m->face_offsets[f + 1]; c++)
                corner_face[c] = f;
    s = edge_buckets_build(m, &ring, rep, nv, &eb);
    if (s)
        goto done;

    for (uint32_t c = 0; c < ni; c++)
        cluster[c] = c;
    for (uint32_t u = 0; u < nv; u++) {
        uint32_t b = eb.offsets[u], e = eb.offsets[u + 1];
        while (b < e) {
            uint32_t run = b + 1;
            while (run < e && (eb.entries[run] >> 32) == (eb.entries[b] >> 32))
                run++;
            if (run - b == 2) {
                uint32_t c1 = (uint32_t)eb.entries[b], c2 = (uint32_t)eb.entries[b + 1];
                uint32_t f1 = triangles ? c1 / 3 : corner_face[c1];
                uint32_t f2 = triangles ? c2 / 3 : corner_face[c2];
                const float *n1 = frames[f1].n, *n2 = frames[f2].n;
                bool smooth = !vec_is_zero(n1) && !vec_is_zero(n2) &&
                              n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2] >= cos_crease;
                if (smooth) {
                    bool forward1 = rep[idx[c1]] == u, forward2 = rep[idx[c2]] == u;
                    if (forward1 != forward2) {
                        uf_union(cluster, c1, ring_next(&ring, c2));
                        uf_union(cluster, ring_next(&ring, c1), c2);
                    } else {
                        uf_union(cluster, c1, c2);
                        uf_union(cluster, ring_next(&ring, c1), ring_next(&ring, c2));
                    }
                }
            }
            b = run;
        }
    }
    corner_ring_free(m, &ring);

    /* Number the clusters in place: roots are their sets' smallest corner, so
     * one ascending pass sees every root before its members. */
    for (uint32_t c = 0; c < ni; c++)
        cluster[c] = uf_find(cluster, c);
    for (uint32_t c = 0; c < ni; c++)
        cluster[c] = cluster[c] == c ? clusters++ : cluster[cluster[c]];

    /* The edge buckets are done with; their memory, already paged in, holds
     * the per-vertex corner lists and the per-cluster sums when it is big
     * enough (it usually is: one cluster per vertex or so). */
    vertex_start = eb.offsets;
    block_bytes = (size_t)ni * 4 + (size_t)clusters * 20;
    if (block_bytes <= (size_t)eb.count * 8) {
        block = eb.entries;
    } else if (!(block = scratch_alloc(a, block_bytes, 1))) {
        s = geo_fail_oom();
        goto done;
    }
    acc = block;
    stamp = (uint32_t *)(acc + (size_t)clusters * 3);
    assign = stamp + clusters;
    vertex_corners = assign + clusters;
    memset(acc, 0, (size_t)clusters * 12);
    for (uint32_t f = 0; f < nf; f++) {
        const uint32_t *c = geo_mesh_face(m, f);
        uint32_t n = geo_mesh_face_size(m, f), base = m->face_offsets[f];
        for (uint32_t i = 0; i < n; i++) {
            float w = corner_weight(m, weight, &frames[f], c, n, i);
            float *d = acc + (size_t)cluster[base + i] * 3;
            d[0] += w * frames[f].n[0];
            d[1] += w * frames[f].n[1];
            d[2] += w * frames[f].n[2];
        }
    }

    /* Corners grouped by vertex (counting sort). */
    memset(vertex_start, 0, ((size_t)nv + 1) * 4);
    for (uint32_t c = 0; c < ni; c++)
        vertex_start[idx[c] + 1]++;
    for (uint32_t v = 0; v < nv; v++)
        vertex_start[v + 1] += vertex_start[v];
    for (uint32_t c = 0; c < ni; c++)
        vertex_corners[vertex_start[idx[c]]++] = c;
    memmove(vertex_start + 1, vertex_start, (size_t)nv * 4);
    vertex_start[0] = 0;

    /* Two passes over each vertex's clusters: count the copies needed, grow
     * the vertex arrays once, then assign. The first cluster met at a vertex
     * keeps the vertex's own index. */
    uint64_t extra = 0;
    for (int pass = 0; pass < 2; pass++) {
        memset(stamp, 0, (size_t)clusters * 4);
        uint32_t next_new = nv;
        for (uint32_t v = 0; v < nv; v++) {
            uint32_t b = vertex_start[v], e = vertex_start[v + 1];
            if (b == e)
                continue;
            uint32_t main_cluster = cluster[vertex_corners[b]];
            for (uint32_t i = b; i < e; i++)
                if (!vec_is_zero(acc + (size_t)cluster[vertex_corners[i]] * 3)) {
                    main_cluster = cluster[vertex_corners[i]];
                    break;
                }
            bool first = true;
            for (uint32_t i = b; i < e; i++) {
                uint32_t c = vertex_corners[i], k = cluster[c];
                if (vec_is_zero(acc + (size_t)k * 3))
                    k = main_cluster;
                if (stamp[k] != v + 1) {
                    stamp[k] = v + 1;
                    if (pass == 0) {
                        extra += !first;
                    } else {
                        uint32_t out = v;
                        if (!first) {
                            out = next_new++;
                            memcpy(m->positions + (size_t)out * 3, m->positions + (size_t)v * 3, 12);
                            if (m->uvs)
                                memcpy(m->uvs + (size_t)out * 2, m->uvs + (size_t)v * 2, 8);
                            if (m->colors)
                                memcpy(m->colors + (size_t)out * 4, m->colors + (size_t)v * 4, 16);
                            if (m->vertex_origin)
                                m->vertex_origin[out] = m->vertex_origin[v];
                        }
                        assign[k] = out;
                        store_unit(m->normals + (size_t)out * 3, acc + (size_t)k * 3);
                    }
                    first = false;
                }
                if (pass == 1)
                    idx[c] = assign[k];
            }
        }
        if (pass == 0) {
            if ((uint64_t)nv + extra > UINT32_MAX) {
                s = geo_fail(GEO_ERR_LIMIT, "normals: splitting creases needs %llu vertices, over the 32-bit limit",
                             (unsigned long long)(nv + extra));
                goto done;
            }
            s = geo_mesh_add_vertices(m, (uint32_t)extra, NULL);
            if (s)
                goto done;
            memset(m->normals, 0, (size_t)nv * 12); /* unreferenced vertices keep (0, 0, 0) */
        }
    }
done:
    if (block && block != (void *)eb.entries)
        scratch_free(a, block, block_bytes, 1);
    edge_buckets_free(m, &eb);
    corner_ring_free(m, &ring);
    scratch_free(a, cluster, ni, 4);
    scratch_free(a, corner_face, ni, 4);
    return s;
}

geo_status geo_mesh_compute_normals(geo_mesh *m, const geo_normal_options *options)
{
    geo_normal_options o = options ? *options : geo_normal_options_default();
    if (o.weight != GEO_NORMAL_WEIGHT_AREA && o.weight != GEO_NORMAL_WEIGHT_ANGLE &&
        o.weight != GEO_NORMAL_WEIGHT_UNIFORM)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "normals: unknown weighting %d", (int)o.weight);
    if (!(o.crease_angle_degrees >= 0.0f && o.crease_angle_degrees <= 180.0f))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "normals: crease angle must be 0 to 180 degrees, got %g",
                        (double)o.crease_angle_degrees);
    geo_status s = geo_mesh_check(m);
    if (s)
        return s;
    const geo_allocator *a = m->allocator;
    const uint32_t nv = m->vertex_count, nf = m->face_count;
    s = geo_mesh_enable_attributes(m, GEO_ATTR_NORMAL);
    if (s)
        return s;
    const bool creased = o.crease_angle_degrees > 0.0f;
    face_frame *frames = creased ? scratch_alloc(a, nf, sizeof(face_frame)) : NULL;
    uint32_t *rep = scratch_alloc(a, nv, 4);
    if ((creased && !frames) || !rep)
        s = geo_fail_oom();
    if (!s)
        s = position_representatives(m, rep);
    if (!s && creased) {
        for (uint32_t f = 0; f < nf; f++)
            face_frame_of(m, f, &frames[f]);
        s = normals_creased(m, o.weight, frames, rep, o.crease_angle_degrees);
    } else if (!s) {
        s = normals_smooth(m, o.weight, rep);
    }
    scratch_free(a, frames, nf, sizeof(face_frame));
    scratch_free(a, rep, nv, 4);
    return s;
}

/* ---- transform and flip ------------------------------------------------ */

static void reverse_winding(geo_mesh *m)
{
    /* The first corner stays first so the fan apex (§4.13) is unchanged. */
    for (uint32_t f = 0; f < m->face_count; f++) {
        uint32_t *c = m->indices + m->face_offsets[f];
        uint32_t n = geo_mesh_face_size(m, f);
        for (uint32_t i = 1, j = n - 1; i < j; i++, j--) {
            uint32_t t = c[i];
            c[i] = c[j];
            c[j] = t;
        }
    }
}

void geo_mesh_flip(geo_mesh *m)
{
    reverse_winding(m);
    if (m->normals)
        for (size_t i = 0; i < (size_t)m->vertex_count * 3; i++)
            m->normals[i] = -m->normals[i];
}

static inline void transform_point(const double *t, bool projective, const float *p, double *out)
{
    double x = p[0], y = p[1], z = p[2];
    out[0] = t[0] * x + t[4] * y + t[8] * z + t[12];
    out[1] = t[1] * x + t[5] * y + t[9] * z + t[13];
    out[2] = t[2] * x + t[6] * y + t[10] * z + t[14];
    if (projective) {
        double w = t[3] * x + t[7] * y + t[11] * z + t[15];
        out[0] /= w;
        out[1] /= w;
        out[2] /= w;
    }
}

geo_status geo_mesh_transform(geo_mesh *m, const float matrix[16])
{
    geo_status s = geo_mesh_check(m);
    if (s)
        return s;
    double t[16];
    for (int i = 0; i < 16; i++) {
        if (!isfinite(matrix[i]))
            return geo_fail(GEO_ERR_INVALID_ARGUMENT, "transform: matrix element %d is not finite", i);
        t[i] = matrix[i];
    }
    bool projective = t[3] != 0 || t[7] != 0 || t[11] != 0 || t[15] != 1;
    /* Check every result first so a failure leaves the mesh untouched. */
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        double q[3];
        transform_point(t, projective, m->positions + (size_t)v * 3, q);
        for (int k = 0; k < 3; k++)
            if (!(fabs(q[k]) <= FLT_MAX))
                return geo_fail(GEO_ERR_INVALID_ARGUMENT,
                                "transform: vertex %u maps outside the float range (or to infinity)", v);
    }
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        double q[3];
        transform_point(t, projective, m->positions + (size_t)v * 3, q);
        for (int k = 0; k < 3; k++)
            m->positions[(size_t)v * 3 + k] = (float)q[k];
    }

    /* §7.11: normals go through the inverse transpose of the linear part,
     * (R^-1)^T = cofactor(R) / det(R). Only the direction matters, so the
     * cofactor matrix times the sign of det serves, and stays defined for a
     * singular matrix (flattening), where it gives the flattened normal. */
    double r[3][3]; /* r[row][col] */
    for (int row = 0; row < 3; row++)
        for (int col = 0; col < 3; col++)
            r[row][col] = t[col * 4 + row];
    double cof[3][3];
    for (int row = 0; row < 3; row++)
        for (int col = 0; col < 3; col++) {
            int r1 = (row + 1) % 3, r2 = (row + 2) % 3, c1 = (col + 1) % 3, c2 = (col + 2) % 3;
            cof[row][col] = r[r1][c1] * r[r2][c2] - r[r1][c2] * r[r2][c1];
        }
    double det = r[0][0] * cof[0][0] + r[0][1] * cof[0][1] + r[0][2] * cof[0][2];
    double sign = det < 0 ? -1.0 : 1.0;
    if (m->normals)
        for (uint32_t v = 0; v < m->vertex_count; v++) {
            float *n = m->normals + (size_t)v * 3;
            double q[3], len2 = 0;
            for (int k = 0; k < 3; k++) {
                q[k] = sign * (cof[k][0] * n[0] + cof[k][1] * n[1] + cof[k][2] * n[2]);
                len2 += q[k] * q[k];
            }
            double inv = len2 > 0 && isfinite(len2) ? 1.0 / sqrt(len2) : 0.0;
            for (int k = 0; k < 3; k++)
                n[k] = (float)(q[k] * inv);
        }
    /* A mirror turns counter-clockwise faces clockwise; re-wind so they keep
     * facing out. */
    if (det < 0)
        reverse_winding(m);
    return GEO_OK;
}
