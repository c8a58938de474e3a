/* geo info FILE [--json]: counts, bounds, area, volume and topology; for a
 * glTF also its scene (nodes, meshes, primitives, materials, textures,
 * extensions). */
#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/scene.h"

/* Lists longer than this are cut in the text summary (--json has them all). */
#define INFO_LIST_MAX 32

static const char *or_dash(const char *s)
{
    return s && s[0] ? s : "-";
}

static void print_texture_ref(const char *label, const geo_texture_ref *t)
{
    if (t->texture < 0)
        return;
    printf(", %s texture %d", label, t->texture);
    if (t->texcoord)
        printf(" (TEXCOORD_%u)", t->texcoord);
}

static void print_scene_text(const geo_scene *sc)
{
    uint32_t primitives = 0;
    for (uint32_t m = 0; m < sc->mesh_count; m++)
        primitives += sc->meshes[m].primitive_count;
    printf("  scene        %u nodes, %u meshes (%u primitives), %u materials, %u textures, %u images, "
           "%u samplers, %u scenes",
           sc->node_count, sc->mesh_count, primitives, sc->material_count, sc->texture_count, sc->image_count,
           sc->sampler_count, sc->scene_count);
    if (sc->default_scene >= 0)
        printf(" (default %d)", sc->default_scene);
    printf("\n");
    if (sc->generator)
        printf("  generator    %s\n", sc->generator);
    if (sc->extensions_used_count) {
        printf("  extensions  ");
        for (uint32_t i = 0; i < sc->extensions_used_count; i++) {
            bool required = false;
            for (uint32_t k = 0; k < sc->extensions_required_count; k++)
                required = required || strcmp(sc->extensions_required[k], sc->extensions_used[i]) == 0;
            printf(" %s%s", sc->extensions_used[i], required ? " (required)" : "");
        }
        printf("\n");
    }
    uint32_t shown = 0;
    for (uint32_t m = 0; m < sc->mesh_count; m++)
        for (uint32_t p = 0; p < sc->meshes[m].primitive_count; p++, shown++) {
            if (shown == INFO_LIST_MAX) {
                printf("  ...          %u more primitives\n", primitives - shown);
                m = sc->mesh_count - 1;
                break;
            }
            const geo_scene_primitive *pr = &sc->meshes[m].primitives[p];
            printf("  mesh %u.%u     %s \"%s\": %u vertices, %u triangles, %u lines, %u points, material %d\n", m, p,
                   geo_primitive_mode_name(pr->mode), or_dash(sc->meshes[m].name), pr->mesh->vertex_count,
                   pr->mesh->face_count, pr->mesh->line_count, pr->mesh->point_count, pr->material);
        }
    for (uint32_t i = 0; i < sc->material_count && i < INFO_LIST_MAX; i++) {
        const geo_scene_material *mt = &sc->materials[i];
        printf("  material %-3u \"%s\": base colour [%g %g %g %g]", i, or_dash(mt->name), mt->base_color[0],
               mt->base_color[1], mt->base_color[2], mt->base_color[3]);
        print_texture_ref("base colour", &mt->base_color_texture);
        printf(", metallic %g, roughness %g", mt->metallic, mt->roughness);
        print_texture_ref("metallic-roughness", &mt->metallic_roughness_texture);
        print_texture_ref("normal", &mt->normal_texture);
        print_texture_ref("occlusion", &mt->occlusion_texture);
        print_texture_ref("emissive", &mt->emissive_texture);
        printf(", %s", geo_alpha_mode_name(mt->alpha_mode));
        if (mt->alpha_mode == GEO_ALPHA_MASK)
            printf(" %g", mt->alpha_cutoff);
        printf("%s%s\n", mt->double_sided ? ", double-sided" : "", mt->unlit ? ", unlit" : "");
    }
    if (sc->material_count > INFO_LIST_MAX)
        printf("  ...          %u more materials\n", sc->material_count - INFO_LIST_MAX);
    for (uint32_t i = 0; i < sc->texture_count && i < INFO_LIST_MAX; i++) {
        const geo_scene_texture *t = &sc->textures[i];
        printf("  texture %-4u image %d, sampler %d", i, t->image, t->sampler);
        if (t->image >= 0) {
            const geo_scene_image *im = &sc->images[t->image];
            if (im->uri)
                printf(": %s", im->uri);
            else
                printf(": %zu bytes embedded", im->size);
            if (im->mime_type)
                printf(" (%s)", im->mime_type);
        }
        printf("\n");
    }
    if (sc->texture_count > INFO_LIST_MAX)
        printf("  ...          %u more textures\n", sc->texture_count - INFO_LIST_MAX);
}

static void json_texture_ref(cli_json *j, const char *key, const geo_texture_ref *t)
{
    if (t->texture < 0) {
        cli_json_null(j, key);
        return;
    }
    cli_json_object_begin(j, key);
    cli_json_int(j, "texture", t->texture);
    cli_json_int(j, "texcoord", t->texcoord);
    cli_json_number(j, "scale", t->scale);
    cli_json_object_end(j);
}

static void print_scene_json(cli_json *j, const geo_scene *sc)
{
    cli_json_object_begin(j, "scene");
    cli_json_int(j, "nodes", sc->node_count);
    cli_json_int(j, "scenes", sc->scene_count);
    cli_json_int(j, "default_scene", sc->default_scene);
    cli_json_int(j, "samplers", sc->sampler_count);
    cli_json_array_begin(j, "extensions_used");
    for (uint32_t i = 0; i < sc->extensions_used_count; i++)
        cli_json_string(j, NULL, sc->extensions_used[i]);
    cli_json_array_end(j);
    cli_json_array_begin(j, "extensions_required");
    for (uint32_t i = 0; i < sc->extensions_required_count; i++)
        cli_json_string(j, NULL, sc->extensions_required[i]);
    cli_json_array_end(j);
    cli_json_array_begin(j, "meshes");
    for (uint32_t m = 0; m < sc->mesh_count; m++) {
        cli_json_object_begin(j, NULL);
        if (sc->meshes[m].name)
            cli_json_string(j, "name", sc->meshes[m].name);
        else
            cli_json_null(j, "name");
        cli_json_array_begin(j, "primitives");
        for (uint32_t p = 0; p < sc->meshes[m].primitive_count; p++) {
            const geo_scene_primitive *pr = &sc->meshes[m].primitives[p];
            cli_json_object_begin(j, NULL);
            cli_json_string(j, "mode", geo_primitive_mode_name(pr->mode));
            cli_json_int(j, "vertices", pr->mesh->vertex_count);
            cli_json_int(j, "triangles", pr->mesh->face_count);
            cli_json_int(j, "lines", pr->mesh->line_count);
            cli_json_int(j, "points", pr->mesh->point_count);
            cli_json_int(j, "material", pr->material);
            cli_json_object_end(j);
        }
        cli_json_array_end(j);
        cli_json_object_end(j);
    }
    cli_json_array_end(j);
    cli_json_array_begin(j, "materials");
    for (uint32_t i = 0; i < sc->material_count; i++) {
        const geo_scene_material *mt = &sc->materials[i];
        cli_json_object_begin(j, NULL);
        if (mt->name)
            cli_json_string(j, "name", mt->name);
        else
            cli_json_null(j, "name");
        cli_json_array_begin(j, "base_color");
        for (int k = 0; k < 4; k++)
            cli_json_number(j, NULL, mt->base_color[k]);
        cli_json_array_end(j);
        json_texture_ref(j, "base_color_texture", &mt->base_color_texture);
        cli_json_number(j, "metallic", mt->metallic);
        cli_json_number(j, "roughness", mt->roughness);
        json_texture_ref(j, "metallic_roughness_texture", &mt->metallic_roughness_texture);
        json_texture_ref(j, "normal_texture", &mt->normal_texture);
        json_texture_ref(j, "occlusion_texture", &mt->occlusion_texture);
        json_texture_ref(j, "emissive_texture", &mt->emissive_texture);
        cli_json_array_begin(j, "emissive");
        for (int k = 0; k < 3; k++)
            cli_json_number(j, NULL, mt->emissive[k]);
        cli_json_array_end(j);
        cli_json_string(j, "alpha_mode", geo_alpha_mode_name(mt->alpha_mode));
        cli_json_number(j, "alpha_cutoff", mt->alpha_cutoff);
        cli_json_bool(j, "double_sided", mt->double_sided);
        cli_json_bool(j, "unlit", mt->unlit);
        cli_json_object_end(j);
    }
    cli_json_array_end(j);
    cli_json_array_begin(j, "textures");
    for (uint32_t i = 0; i < sc->texture_count; i++) {
        cli_json_object_begin(j, NULL);
        cli_json_int(j, "image", sc->textures[i].image);
        cli_json_int(j, "sampler", sc->textures[i].sampler);
        cli_json_object_end(j);
    }
    cli_json_array_end(j);
    cli_json_array_begin(j, "images");
    for (uint32_t i = 0; i < sc->image_count; i++) {
        const geo_scene_image *im = &sc->images[i];
        cli_json_object_begin(j, NULL);
        if (im->uri)
            cli_json_string(j, "uri", im->uri);
        else
            cli_json_null(j, "uri");
        if (im->mime_type)
            cli_json_string(j, "mime_type", im->mime_type);
        else
            cli_json_null(j, "mime_type");
        cli_json_int(j, "embedded_bytes", (long long)im->size);
        cli_json_object_end(j);
    }
    cli_json_array_end(j);
    cli_json_object_end(j);
}

static void usage(FILE *out)
{
    fprintf(out, "Usage: geo info FILE [--json] [--from FMT]\n\n"
                 "Prints vertex/face counts, bounds, area, volume (closed meshes) and topology:\n"
                 "boundary and non-manifold edges, components, Euler characteristic. A glTF (.gltf, .glb)\n"
                 "is measured as its default scene flattened, and its scene is listed: nodes, meshes and\n"
                 "their primitives, materials, textures, images and extensions.\n\n"
                 CLI_HELP_FROM CLI_HELP_JSON CLI_HELP_QUIET CLI_HELP_OLD_FORMAT_FROM);
}

/* The mesh to measure; a glTF is read once as its scene (which info lists)
 * and measured as that scene flattened, as every other command reads it. */
static int read_input(const char *path, const char *from, bool quiet, geo_mesh **mesh, geo_scene **scene,
                      geo_read_stats *stats)
{
    geo_format format = geo_format_from_path(path);
    if (from && geo_format_from_name(from, &format))
        return cli_usage_error("info", "--from: %s", geo_last_error());
    if (format != GEO_FORMAT_GLTF && format != GEO_FORMAT_GLB)
        return cli_read_mesh("info", path, from, quiet, mesh, stats);
    geo_read_options options = geo_read_options_default();
    options.format = format;
    geo_status s = geo_scene_read(path, &options, scene, stats);
    if (s)
        return cli_fail("info", s);
    if (!quiet) {
        uint32_t shown = stats->warning_count < GEO_MAX_WARNINGS ? stats->warning_count : GEO_MAX_WARNINGS;
        for (uint32_t i = 0; i < shown; i++)
            fprintf(stderr, "geo info: warning: %s\n", stats->warnings[i]);
        if (stats->warning_count > shown)
            fprintf(stderr, "geo info: %u more warnings\n", stats->warning_count - shown);
    }
    s = geo_scene_flatten(*scene, GEO_SCENE_NONE, mesh);
    if (s) {
        char message[512];
        snprintf(message, sizeof message, "%s", geo_last_error());
        geo_scene_destroy(*scene);
        *scene = NULL;
        return cli_fail("info", geo_fail(s, "%s: %s", path, message));
    }
    return CLI_EXIT_OK;
}

static int run(int argc, char **argv)
{
    static const struct option longopts[] = {CLI_LONGOPT_FROM,       CLI_LONGOPT_JSON,
                                             CLI_LONGOPT_QUIET,      CLI_LONGOPT_OLD_FORMAT,
                                             {"help", no_argument, 0, 'h'}, {0, 0, 0, 0}};
    cli_io io = {.old_format = CLI_OLD_FORMAT_FROM};
    int c;
    while ((c = getopt_long(argc, argv, "jf:qh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("info", "unknown option");
        }
    }
    if (optind + 1 != argc)
        return cli_usage_error("info", "expected exactly one input file");
    const char *path = argv[optind];

    geo_mesh *mesh;
    geo_read_stats stats;
    bool json = io.json;
    geo_scene *scene = NULL;
    int rc = read_input(path, io.from, io.quiet || json, &mesh, &scene, &stats);
    if (rc)
        return rc;
    geo_mesh_report report;
    geo_status s = geo_mesh_validate(mesh, &report);
    if (s) {
        geo_scene_destroy(scene);
        geo_mesh_destroy(mesh);
        return cli_fail("info", s);
    }
    geo_bounds bounds;
    geo_mesh_bounds(mesh, &bounds);
    uint64_t triangles = 0, polygons = 0;
    for (uint32_t f = 0; f < mesh->face_count; f++)
        if (geo_mesh_face_size(mesh, f) == 3)
            triangles++;
        else
            polygons++;
    double area = geo_mesh_area(mesh);
    bool has_volume = report.closed && report.oriented && mesh->face_count > 0;
    double volume = has_volume ? geo_mesh_volume(mesh) : 0.0;

    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "file", path);
        cli_json_string(&j, "format", geo_format_name(stats.format));
        cli_json_int(&j, "vertices", mesh->vertex_count);
        cli_json_int(&j, "faces", mesh->face_count);
        cli_json_int(&j, "triangles", (long long)triangles);
        cli_json_int(&j, "polygons", (long long)polygons);
        cli_json_int(&j, "lines", mesh->line_count);
        cli_json_int(&j, "points", mesh->point_count);
        cli_json_object_begin(&j, "bbox");
        cli_json_array_begin(&j, "min");
        for (int k = 0; k < 3; k++)
            cli_json_number(&j, NULL, bounds.min[k]);
        cli_json_array_end(&j);
        cli_json_array_begin(&j, "max");
        for (int k = 0; k < 3; k++)
            cli_json_number(&j, NULL, bounds.max[k]);
        cli_json_array_end(&j);
        cli_json_object_end(&j);
        cli_json_number(&j, "diagonal", geo_mesh_diagonal(mesh));
        cli_json_number(&j, "area", area);
        if (has_volume)
            cli_json_number(&j, "volume", volume);
        else
            cli_json_null(&j, "volume");
        cli_json_int(&j, "edges", (long long)report.edges);
        cli_json_int(&j, "boundary_edges", (long long)report.boundary_edges);
        cli_json_int(&j, "nonmanifold_edges", (long long)report.nonmanifold_edges);
        cli_json_int(&j, "nonmanifold_vertices", report.nonmanifold_vertices);
        cli_json_int(&j, "inconsistent_edges", (long long)report.inconsistent_edges);
        cli_json_int(&j, "degenerate_faces", report.degenerate_faces);
        cli_json_int(&j, "duplicate_faces", report.duplicate_faces);
        cli_json_int(&j, "unreferenced_vertices", report.unreferenced_vertices);
        cli_json_int(&j, "components", report.components);
        cli_json_int(&j, "euler", (long long)report.euler);
        cli_json_bool(&j, "closed", report.closed);
        cli_json_bool(&j, "manifold", report.manifold);
        cli_json_int(&j, "groups", mesh->group_count);
        cli_json_int(&j, "materials", mesh->material_count);
        cli_json_bool(&j, "normals", mesh->normals != NULL);
        cli_json_bool(&j, "uvs", mesh->uvs != NULL);
        cli_json_bool(&j, "colors", mesh->colors != NULL);
        if (scene)
            print_scene_json(&j, scene);
        cli_json_end(&j);
    } else {
        printf("%s (%s)\n", path, geo_format_name(stats.format));
        printf("  vertices     %u%s%s%s\n", mesh->vertex_count, mesh->normals ? " +normals" : "",
               mesh->uvs ? " +uvs" : "", mesh->colors ? " +colors" : "");
        printf("  faces        %u (%llu triangles, %llu polygons)\n", mesh->face_count,
               (unsigned long long)triangles, (unsigned long long)polygons);
        if (mesh->line_count || mesh->point_count)
            printf("  lines        %u, points %u\n", mesh->line_count, mesh->point_count);
        printf("  bbox         [%g %g %g] - [%g %g %g]\n", bounds.min[0], bounds.min[1], bounds.min[2],
               bounds.max[0], bounds.max[1], bounds.max[2]);
        printf("  area         %.9g\n", area);
        if (has_volume)
            printf("  volume       %.9g\n", volume);
        else
            printf("  volume       - (not closed)\n");
        printf("  edges        %llu (%llu boundary, %llu non-manifold)\n", (unsigned long long)report.edges,
               (unsigned long long)report.boundary_edges, (unsigned long long)report.nonmanifold_edges);
        printf("  components   %u, Euler characteristic %lld\n", report.components, (long long)report.euler);
        if (report.degenerate_faces || report.duplicate_faces || report.nonmanifold_vertices ||
            report.unreferenced_vertices || report.inconsistent_edges)
            printf("  issues       %u degenerate faces, %u duplicate faces, %u non-manifold vertices,\n"
                   "               %u unreferenced vertices, %llu inconsistently oriented edges\n",
                   report.degenerate_faces, report.duplicate_faces, report.nonmanifold_vertices,
                   report.unreferenced_vertices, (unsigned long long)report.inconsistent_edges);
        if (mesh->group_count || mesh->material_count)
            printf("  groups       %u, materials %u\n", mesh->group_count, mesh->material_count);
        if (scene)
            print_scene_text(scene);
    }
    geo_scene_destroy(scene);
    geo_mesh_destroy(mesh);
    return CLI_EXIT_OK;
}

const geo_cli_command geo_cli_cmd_info = {"info", "print counts, bounds, area, volume and topology of a mesh",
                                          run, NULL};
