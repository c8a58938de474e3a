/* geo subdivide: Catmull-Clark / Loop uniform refinement (OpenSubdiv or the C implementation). */
#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/subdivide.h"

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo subdivide IN --scheme catmark|loop --level L [--limit] -o OUT\n\n"
            "Uniform subdivision: Catmull-Clark (any polygons, gives quads) or Loop (triangles;\n"
            "polygons are fan-triangulated first). UVs are carried as face-varying data.\n\n"
            "  --scheme S         catmark (default) | loop\n"
            "  --level L          refinement levels (default 1)\n"
            "  --limit            move the result onto the limit surface, with limit normals\n"
            "  --backend B        auto (default) | builtin | opensubdiv\n"
            CLI_HELP_MEMORY_LIMIT
            "                     (the output's size comes from the level and the face count,\n"
            "                     so a level past it is refused once the mesh is read: exit 1)\n"
            CLI_HELP_OUTPUT CLI_HELP_FROM CLI_HELP_TO CLI_HELP_JSON CLI_HELP_QUIET CLI_HELP_OLD_FORMAT_FROM);
}

static int run(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"scheme", required_argument, 0, 's'}, {"level", required_argument, 0, 'l'},
        {"limit", no_argument, 0, 'L'},        {"backend", required_argument, 0, 'b'},
        CLI_LONGOPT_MEMORY_LIMIT,
        CLI_LONGOPT_OUTPUT,                    CLI_LONGOPT_FROM,
        CLI_LONGOPT_TO,                        CLI_LONGOPT_JSON,
        CLI_LONGOPT_QUIET,                     CLI_LONGOPT_OLD_FORMAT,
        {"help", no_argument, 0, 'h'},         {0, 0, 0, 0}};
    geo_subdivide_options o = geo_subdivide_options_default();
    o.memory_limit = CLI_MEMORY_LIMIT_DEFAULT;
    cli_io io = {.old_format = CLI_OLD_FORMAT_FROM};
    int c;
    while ((c = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case 's':
            if (geo_subdivision_scheme_from_name(optarg, &o.scheme))
                return cli_usage_error("subdivide", "--scheme: %s", geo_last_error());
            break;
        case 'l':
            if (!cli_parse_uint("subdivide", "--level", optarg, 1, 1000, &o.level))
                return CLI_EXIT_USAGE;
            break;
        case 'L': o.limit = true; break;
        case 'b':
            if (geo_subdivision_backend_from_name(optarg, &o.backend))
                return cli_usage_error("subdivide", "--backend: %s", geo_last_error());
            break;
        case CLI_OPT_MEMORY_LIMIT:
            if (!cli_parse_memory_limit("subdivide", optarg, &o.memory_limit))
                return CLI_EXIT_USAGE;
            break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("subdivide", "unknown option");
        }
    }
    geo_mesh *in;
    io.read_memory_limit = o.memory_limit; /* the input counts against the limit too */
    int rc = cli_mesh_filter_read("subdivide", &io, argc - optind, argv + optind, &in);
    io.input = argv[optind];
    if (rc)
        return rc;
    geo_mesh *out;
    geo_subdivide_stats st;
    geo_status s = geo_mesh_subdivide(in, &o, &out, &st);
    uint32_t faces_in = in->face_count;
    geo_mesh_destroy(in);
    if (s == GEO_ERR_INVALID_DATA || s == GEO_ERR_LIMIT) {
        /* the input's fault: named, so it is never taken for the output's */
        fprintf(stderr, "geo subdivide: %s: %s\n", argv[optind], geo_last_error());
        return cli_exit_code(s);
    }
    if (s)
        return cli_fail("subdivide", s);
    rc = cli_mesh_filter_write("subdivide", &io, out);
    if (rc)
        return rc;
    if (io.json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "scheme", geo_subdivision_scheme_name(o.scheme));
        cli_json_int(&j, "level", o.level);
        cli_json_bool(&j, "limit", o.limit);
        cli_json_string(&j, "backend", st.backend);
        cli_json_int(&j, "faces_in", faces_in);
        cli_json_int(&j, "vertices", st.vertices);
        cli_json_int(&j, "faces", st.faces);
        cli_json_number(&j, "seconds", st.seconds);
        cli_json_end(&j);
    }
    if (!io.quiet)
        fprintf(stderr, "geo subdivide: %u faces -> %s level %u (%s) -> %u vertices, %u faces -> %s\n", faces_in,
                o.scheme == GEO_SUBDIVISION_LOOP ? "Loop" : "Catmull-Clark", o.level, st.backend, st.vertices,
                st.faces, io.output);
    return CLI_EXIT_OK;
}

static int demo(const char *dir, FILE *log)
{
    static const float v[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                  {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
    static const uint32_t f[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    geo_mesh *cube;
    geo_status s = geo_mesh_create(NULL, &cube);
    for (int i = 0; i < 8 && !s; i++)
        s = geo_mesh_add_vertex(cube, v[i][0], v[i][1], v[i][2], NULL);
    if (!s)
        s = geo_mesh_add_faces(cube, &f[0][0], 6, 4);
    if (s)
        return cli_fail("subdivide", s);
    static const struct { const char *file; geo_subdivision_scheme scheme; uint32_t level; bool limit; const char *what; } items[] = {
        {"subdiv_cube_catmark.obj", GEO_SUBDIVISION_CATMULL_CLARK, 3, false, "cube, 3 levels of Catmull-Clark"},
        {"subdiv_cube_limit.obj", GEO_SUBDIVISION_CATMULL_CLARK, 3, true, "the same on the limit surface, limit normals"},
        {"subdiv_cube_loop.obj", GEO_SUBDIVISION_LOOP, 3, false, "cube fan-triangulated, 3 levels of Loop"}};
    char path[4096];
    int rc = CLI_EXIT_OK;
    for (size_t i = 0; i < sizeof items / sizeof items[0] && !rc; i++) {
        geo_subdivide_options o = geo_subdivide_options_default();
        o.scheme = items[i].scheme;
        o.level = items[i].level;
        o.limit = items[i].limit;
        geo_mesh *out;
        geo_subdivide_stats st;
        s = geo_mesh_subdivide(cube, &o, &out, &st);
        if (s) {
            rc = cli_fail("subdivide", s);
            break;
        }
        rc = cli_write_mesh("subdivide", cli_path(path, sizeof path, dir, items[i].file), NULL, out, NULL);
        if (!rc)
            fprintf(log, "%s: %s (%s, %u faces)\n", items[i].file, items[i].what, st.backend, st.faces);
        geo_mesh_destroy(out);
    }
    geo_mesh_destroy(cube);
    return rc;
}

const geo_cli_command geo_cli_cmd_subdivide = {"subdivide", "Catmull-Clark / Loop subdivision (OpenSubdiv or built in)",
                                               run, demo};
