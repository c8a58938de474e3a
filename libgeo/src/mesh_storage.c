/* geo_mesh storage (book §8.1): growable arrays, create / copy / destroy,
 * adding vertices, faces, lines, points, groups and materials, append. */
#include <string.h>

#include "geo/mesh.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/mesh_storage.h"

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

void geo_material_free_strings(const geo_allocator *a, geo_material *mat)
{
    geo_strfree(a, mat->name);
    geo_strfree(a, mat->map_ambient);
    geo_strfree(a, mat->map_diffuse);
    geo_strfree(a, mat->map_specular);
    geo_strfree(a, mat->map_shininess);
    geo_strfree(a, mat->map_opacity);
    geo_strfree(a, mat->map_bump);
}

static void free_groups_and_materials(geo_mesh *m)
{
    const geo_allocator *a = m->allocator;
    for (uint32_t i = 0; i < m->group_count; i++)
        geo_strfree(a, m->groups[i].name);
    for (uint32_t i = 0; i < m->material_count; i++)
        geo_material_free_strings(a, &m->materials[i]);
    geo_strfree(a, m->material_library);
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
        m->material_library = geo_strdup(m->allocator, src->material_library);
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
    char *copy = geo_strdup(m->allocator, name ? name : "");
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
    mat.name = geo_strdup(a, src->name ? src->name : "");
    mat.map_ambient = geo_strdup(a, src->map_ambient);
    mat.map_diffuse = geo_strdup(a, src->map_diffuse);
    mat.map_specular = geo_strdup(a, src->map_specular);
    mat.map_shininess = geo_strdup(a, src->map_shininess);
    mat.map_opacity = geo_strdup(a, src->map_opacity);
    mat.map_bump = geo_strdup(a, src->map_bump);
    if (!mat.name || (src->map_ambient && !mat.map_ambient) || (src->map_diffuse && !mat.map_diffuse) ||
        (src->map_specular && !mat.map_specular) || (src->map_shininess && !mat.map_shininess) ||
        (src->map_opacity && !mat.map_opacity) || (src->map_bump && !mat.map_bump)) {
        geo_material_free_strings(a, &mat);
        return geo_fail_oom();
    }
    m->materials[m->material_count] = mat;
    if (index)
        *index = m->material_count;
    m->material_count++;
    return GEO_OK;
}

geo_status geo_mesh_enable_face_materials(geo_mesh *m)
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
        s = geo_mesh_enable_face_materials(dst);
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
