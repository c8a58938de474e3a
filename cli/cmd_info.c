/* geo info FILE [--json]: counts, bounds, area, volume and topology. */
#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "geo/io.h"
#include "geo/mesh.h"

static void usage(FILE *out)
{
    fprintf(out, "Usage: geo info FILE [--json] [--from FMT]\n\n"
                 "Prints vertex/face counts, bounds, area, volume (closed meshes) and topology:\n"
                 "boundary and non-manifold edges, components, Euler characteristic.\n\n"
                 CLI_HELP_FROM CLI_HELP_JSON CLI_HELP_QUIET CLI_HELP_OLD_FORMAT_FROM);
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
    int rc = cli_read_mesh("info", path, io.from, io.quiet || json, &mesh, &stats);
    if (rc)
        return rc;
    geo_mesh_report report;
    geo_status s = geo_mesh_validate(mesh, &report);
    if (s) {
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
    }
    geo_mesh_destroy(mesh);
    return CLI_EXIT_OK;
}

const geo_cli_command geo_cli_cmd_info = {"info", "print counts, bounds, area, volume and topology of a mesh",
                                          run, NULL};
