/* The MTL material library (book §8.2): the reader that fills a mesh's
 * materials from a library's text, and the writer of the library beside an
 * OBJ file. Statements libgeo does not model are skipped (the unknown ones
 * counted into one warning); the map_* options are skipped to keep the file
 * name, which may hold spaces. */
#include "geo/io.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/mesh_storage.h"
#include "internal/obj_text.h"
#include "internal/output.h"

/* ---- reading --------------------------------------------------------------- */

/* Number of arguments each map_* option takes (-o/-s/-t take up to 3 numbers). */
static int map_option_arguments(const char *opt, size_t n, bool *variable)
{
    static const struct {
        const char *name;
        int count;
    } table[] = {{"-blendu", 1}, {"-blendv", 1}, {"-cc", 1}, {"-clamp", 1}, {"-mm", 2}, {"-texres", 1},
                 {"-bm", 1}, {"-boost", 1}, {"-imfchan", 1}, {"-type", 1}, {"-o", 3}, {"-s", 3}, {"-t", 3}};
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++)
        if (keyword_is(opt, n, table[i].name)) {
            *variable = table[i].count == 3;
            return table[i].count;
        }
    return -1;
}

/* The file name of a map_* statement: options skipped, the rest (which may
 * hold spaces) kept as written. */
static const char *map_file_name(const char *text)
{
    const char *p = text;
    for (;;) {
        while (is_space(*p))
            p++;
        if (*p != '-')
            return p;
        const char *o = p;
        while (*p && !is_space(*p))
            p++;
        bool variable = false;
        int count = map_option_arguments(o, (size_t)(p - o), &variable);
        if (count < 0)
            return o; /* not an option: a name starting with '-' */
        for (int i = 0; i < count; i++) {
            while (is_space(*p))
                p++;
            const char *a = p;
            if (!*a)
                return a;
            if (variable && i > 0) {
                float v;
                const char *q;
                if (!geo_parse_float(a, a + strlen(a), &v, &q) || !(is_space(*q) || !*q))
                    break;
            }
            while (*p && !is_space(*p))
                p++;
        }
    }
}

static geo_status set_map(const geo_allocator *a, char **field, const char *text)
{
    const char *file = map_file_name(text);
    char *copy = geo_strdup(a, file);
    if (!copy)
        return geo_fail_oom();
    geo_strfree(a, *field);
    *field = copy;
    return GEO_OK;
}

static uint64_t material_rehash(const void *context, uint32_t id)
{
    const geo_material_index *ix = context;
    return hash_string(ix->mesh->materials[id].name);
}

static bool material_equal(const void *context, uint32_t id, const void *key)
{
    const geo_material_index *ix = context;
    return strcmp(ix->mesh->materials[id].name, key) == 0;
}

void geo_material_index_init(geo_material_index *ix, const geo_mesh *mesh)
{
    memset(ix, 0, sizeof *ix);
    ix->mesh = mesh;
}

void geo_material_index_free(geo_material_index *ix)
{
    if (ix->ready)
        geo_id_table_free(&ix->table);
    ix->ready = false;
    ix->indexed = 0;
}

geo_status geo_material_index_find(geo_material_index *ix, const char *name, uint32_t *out)
{
    const geo_mesh *mesh = ix->mesh;
    *out = NONE;
    if (!ix->ready) {
        geo_status s = geo_id_table_init(&ix->table, mesh->allocator, mesh->material_count, material_rehash, ix);
        if (s)
            return s;
        ix->ready = true;
        ix->indexed = 0;
    }
    ix->table.context = ix; /* the index may have moved since the table was made */
    size_t slot;
    for (; ix->indexed < mesh->material_count; ix->indexed++) {
        const char *n = mesh->materials[ix->indexed].name;
        if (!n)
            continue; /* never matched by name */
        uint64_t h = hash_string(n);
        if (id_table_find(&ix->table, h, material_equal, ix, n, &slot) != UINT32_MAX)
            continue; /* a later duplicate: the first one keeps the name */
        geo_status s = id_table_insert_at(&ix->table, slot, h, ix->indexed);
        if (s) {
            ix->indexed++; /* stored; only the growth failed */
            return s;
        }
    }
    uint32_t id = id_table_find(&ix->table, hash_string(name), material_equal, ix, name, &slot);
    *out = id == UINT32_MAX ? NONE : id;
    return GEO_OK;
}

/* Stores the material being parsed into the mesh (replacing an earlier one of
 * the same name, as a later definition wins in renderers). */
static geo_status commit_material(geo_mesh *mesh, geo_material_index *ix, geo_material *m)
{
    uint32_t existing;
    geo_status s = geo_material_index_find(ix, m->name, &existing);
    if (s) {
        geo_material_free_strings(mesh->allocator, m);
        geo_material_init(m);
        return s;
    }
    if (existing != NONE) {
        geo_material *dst = &mesh->materials[existing];
        char *name = dst->name;
        dst->name = NULL;
        geo_material_free_strings(mesh->allocator, dst);
        *dst = *m;
        geo_strfree(mesh->allocator, dst->name);
        dst->name = name;
        s = GEO_OK;
    } else {
        s = geo_mesh_add_material(mesh, m, NULL);
        geo_material_free_strings(mesh->allocator, m);
    }
    geo_material_init(m);
    return s;
}

static geo_status parse_color(const char **p, const char *end, uint64_t *line, const char *name, float rgb[3])
{
    const char *q = skip_blanks(*p, line);
    if (strncmp(q, "spectral", 8) == 0 || strncmp(q, "xyz", 3) == 0) {
        *p = geo_obj_skip_to_eol(q, line); /* rare CIE forms: keep the default colour */
        return GEO_OK;
    }
    float v[3];
    int n = geo_obj_parse_floats(p, end, line, name, v, 3);
    if (n < 0)
        return GEO_ERR_INVALID_DATA;
    if (n != 1 && n != 3)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: expected 1 or 3 colour components, got %d", name,
                        (unsigned long long)*line, n);
    for (int i = 0; i < 3; i++)
        rgb[i] = v[n == 3 ? i : 0];
    return GEO_OK;
}

static geo_status parse_scalar(const char **p, const char *end, uint64_t *line, const char *name, float *out)
{
    float v[1];
    int n = geo_obj_parse_floats(p, end, line, name, v, 1);
    if (n < 0)
        return GEO_ERR_INVALID_DATA;
    if (n != 1)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: expected a number", name, (unsigned long long)*line);
    *out = v[0];
    return GEO_OK;
}

static geo_status parse_mtl_text(const char *text, const char *end, const char *name, geo_mesh *mesh,
                                 geo_read_stats *stats, geo_material_index *ix)
{
    const geo_allocator *a = mesh->allocator;
    geo_material m;
    geo_material_init(&m);
    bool open = false;
    text_buffer t = {NULL, 0, 0, a};
    uint64_t line = 1, unknown = 0, unknown_line = 0;
    char unknown_kw[32] = "";
    geo_status s = GEO_OK;
    const char *p = text;
    if ((unsigned char)p[0] == 0xef && (unsigned char)p[1] == 0xbb && (unsigned char)p[2] == 0xbf)
        p += 3;
    while (*p && !s) {
        p = skip_blanks(p, &line);
        if (is_eol(*p)) {
            p += eol_length(p);
            line++;
            continue;
        }
        if (*p == '\0')
            break;
        if (*p == '#') {
            p = geo_obj_skip_to_eol(p, &line);
            continue;
        }
        const char *kw = p;
        while (!ends_token(*p) && *p)
            p++;
        size_t n = (size_t)(p - kw);
        float *rgb = NULL;
        char **map = NULL;
        if (keyword_is(kw, n, "newmtl")) {
            s = geo_obj_read_rest(&p, &line, &t);
            if (!s && open)
                s = commit_material(mesh, ix, &m);
            if (!s) {
                m.name = geo_strdup(a, t.size ? t.data : "default");
                if (!m.name)
                    s = geo_fail_oom();
                open = true;
            }
        } else if (!open) {
            if (geo_obj_token_is_plain(kw, n))
                s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: '%.*s' before the first newmtl", name,
                             (unsigned long long)line, (int)n, kw);
            else /* not a statement at all: say so without echoing the line */
                s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: not a material library statement before the first newmtl",
                             name, (unsigned long long)line);
        } else if (keyword_is(kw, n, "Ka")) {
            rgb = m.ambient;
        } else if (keyword_is(kw, n, "Kd")) {
            rgb = m.diffuse;
        } else if (keyword_is(kw, n, "Ks")) {
            rgb = m.specular;
        } else if (keyword_is(kw, n, "Ke")) {
            rgb = m.emissive;
        } else if (keyword_is(kw, n, "Ns")) {
            s = parse_scalar(&p, end, &line, name, &m.shininess);
        } else if (keyword_is(kw, n, "d")) {
            const char *q = skip_blanks(p, &line);
            if (strncmp(q, "-halo", 5) == 0 && ends_token(q[5]))
                p = q + 5;
            s = parse_scalar(&p, end, &line, name, &m.opacity);
        } else if (keyword_is(kw, n, "Tr")) {
            float tr = 0;
            s = parse_scalar(&p, end, &line, name, &tr);
            m.opacity = 1.0f - tr;
        } else if (keyword_is(kw, n, "Ni")) {
            s = parse_scalar(&p, end, &line, name, &m.ior);
        } else if (keyword_is(kw, n, "illum")) {
            float v = 0;
            s = parse_scalar(&p, end, &line, name, &v);
            if (!s && (v != floorf(v) || v < 0 || v > 10))
                s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: illum must be an integer 0..10", name,
                             (unsigned long long)line);
            else if (!s)
                m.illum = (int)v;
        } else if (keyword_is(kw, n, "map_Ka")) {
            map = &m.map_ambient;
        } else if (keyword_is(kw, n, "map_Kd")) {
            map = &m.map_diffuse;
        } else if (keyword_is(kw, n, "map_Ks")) {
            map = &m.map_specular;
        } else if (keyword_is(kw, n, "map_Ns")) {
            map = &m.map_shininess;
        } else if (keyword_is(kw, n, "map_d")) {
            map = &m.map_opacity;
        } else if (keyword_is(kw, n, "map_bump") || keyword_is(kw, n, "bump") || keyword_is(kw, n, "map_Bump")) {
            map = &m.map_bump;
        } else if (keyword_is(kw, n, "Tf") || keyword_is(kw, n, "sharpness") || keyword_is(kw, n, "disp") ||
                   keyword_is(kw, n, "decal") || keyword_is(kw, n, "refl") || keyword_is(kw, n, "map_aat") ||
                   (n >= 2 && kw[0] == 'P') || keyword_is(kw, n, "aniso") || keyword_is(kw, n, "anisor") ||
                   keyword_is(kw, n, "norm") || keyword_is(kw, n, "map_Ke") || (n > 4 && memcmp(kw, "map_", 4) == 0)) {
            p = geo_obj_skip_to_eol(p, &line); /* known statements libgeo does not model */
        } else {
            if (!unknown++) {
                unknown_line = line;
                if (geo_obj_token_is_plain(kw, n))
                    snprintf(unknown_kw, sizeof unknown_kw, "%.*s", (int)n, kw);
            }
            p = geo_obj_skip_to_eol(p, &line);
        }
        if (!s && rgb)
            s = parse_color(&p, end, &line, name, rgb);
        if (!s && map) {
            s = geo_obj_read_rest(&p, &line, &t);
            if (!s && t.size)
                s = set_map(a, map, t.data);
        }
        if (!s) {
            p = skip_blanks(p, &line);
            if (*p && !is_eol(*p)) {
                char tok[40];
                s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: unexpected '%s'", name, (unsigned long long)line,
                             geo_obj_token_text(p, tok, sizeof tok));
            }
        }
    }
    if (!s && open)
        s = commit_material(mesh, ix, &m);
    else
        geo_material_free_strings(a, &m);
    geo_free(a, t.data, t.capacity);
    if (!s && unknown && stats && unknown_kw[0])
        geo_obj_warn(stats, "%s:%llu: skipped %llu unknown statement(s), the first '%s'", name,
                    (unsigned long long)unknown_line, (unsigned long long)unknown, unknown_kw);
    else if (!s && unknown && stats) /* a keyword not fit to quote (binary, a foreign file's line) */
        geo_obj_warn(stats, "%s:%llu: skipped %llu unknown statement(s)", name, (unsigned long long)unknown_line,
                     (unsigned long long)unknown);
    return s;
}

geo_status geo_mtl_read_memory(const void *data, size_t size, const char *name, geo_mesh *mesh,
                               geo_read_stats *stats)
{
    geo_material_index ix;
    geo_material_index_init(&ix, mesh);
    geo_status s = geo_mtl_read_indexed(data, size, name, mesh, stats, &ix);
    geo_material_index_free(&ix);
    return s;
}

geo_status geo_mtl_read_indexed(const void *data, size_t size, const char *name, geo_mesh *mesh,
                                geo_read_stats *stats, geo_material_index *ix)
{
    if (!name)
        name = "<memory>";
    /* A private copy ending in "\n\0" lets the scanners stop on the
     * terminator instead of checking bounds. */
    const geo_allocator *a = mesh->allocator;
    char *text = geo_alloc(a, size + 3);
    if (!text)
        return geo_fail_oom();
    if (size)
        memcpy(text, data, size);
    if (memchr(text, '\0', size)) {
        geo_free(a, text, size + 3);
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: NUL byte in material library (UTF-16 is not supported)", name);
    }
    /* two line breaks: a final '\' continuation still ends in one */
    text[size] = '\n';
    text[size + 1] = '\n';
    text[size + 2] = '\0';
    geo_status s = parse_mtl_text(text, text + size + 2, name, mesh, stats, ix);
    geo_free(a, text, size + 3);
    return s;
}

/* ---- writing --------------------------------------------------------------- */

static void put_mtl_color(obj_writer *w, const char *keyword, const float *rgb)
{
    put_floats_line(w, keyword, rgb, 3);
}

static void put_mtl_map(obj_writer *w, const char *keyword, const char *file)
{
    if (!file)
        return;
    geo_obj_put_text(w, keyword);
    geo_obj_put_text(w, " ");
    geo_obj_put_text(w, file);
    geo_obj_put_text(w, "\n");
}

geo_status geo_mtl_write(const char *mtl_path, const geo_mesh *mesh, char *buf)
{
    for (uint32_t i = 0; i < mesh->material_count; i++) {
        const geo_material *m = &mesh->materials[i];
        if (!all_finite(m->ambient, 3) || !all_finite(m->diffuse, 3) || !all_finite(m->specular, 3) ||
            !all_finite(m->emissive, 3) || !isfinite(m->shininess) || !isfinite(m->opacity) || !isfinite(m->ior))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: material '%s' has a non-finite value", mtl_path, m->name);
    }
    geo_output out;
    geo_status s = geo_output_open(&out, mtl_path, mesh->allocator);
    if (s)
        return s;
    obj_writer w = {out.file, buf, 0, false};
    geo_obj_put_text(&w, "# libgeo " GEO_VERSION_STRING "\n");
    for (uint32_t i = 0; i < mesh->material_count; i++) {
        const geo_material *m = &mesh->materials[i];
        geo_obj_put_text(&w, "\nnewmtl ");
        geo_obj_put_text(&w, material_name(m));
        geo_obj_put_text(&w, "\n");
        put_mtl_color(&w, "Ka", m->ambient);
        put_mtl_color(&w, "Kd", m->diffuse);
        put_mtl_color(&w, "Ks", m->specular);
        put_mtl_color(&w, "Ke", m->emissive);
        put_floats_line(&w, "Ns", &m->shininess, 1);
        put_floats_line(&w, "d", &m->opacity, 1);
        put_floats_line(&w, "Ni", &m->ior, 1);
        reserve_out(&w, 32);
        geo_obj_put_text(&w, "illum ");
        put_u32(&w, (uint32_t)(m->illum < 0 ? 0 : m->illum));
        put_char(&w, '\n');
        put_mtl_map(&w, "map_Ka", m->map_ambient);
        put_mtl_map(&w, "map_Kd", m->map_diffuse);
        put_mtl_map(&w, "map_Ks", m->map_specular);
        put_mtl_map(&w, "map_Ns", m->map_shininess);
        put_mtl_map(&w, "map_d", m->map_opacity);
        put_mtl_map(&w, "map_bump", m->map_bump);
    }
    geo_obj_flush(&w);
    if (w.failed) {
        geo_output_abort(&out);
        return geo_fail(GEO_ERR_IO, "%s: write failed", mtl_path);
    }
    return geo_output_commit(&out);
}

