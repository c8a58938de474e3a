/* geo pn: curved PN triangles over any mesh (book §8.13, Vlachos et al. 2001). */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "demo_inputs.h"
#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/patch.h"
#include "geo/pn.h"

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo pn IN --level N [options] -o OUT\n\n"
            "Replaces every triangle by a curved PN triangle (cubic geometry from the corner\n"
            "positions and normals, quadratic normal field) tessellated with N segments per edge.\n"
            "Uses the mesh's normals, or angle-weighted ones when it has none; polygons are\n"
            "fan-triangulated first. Triangles that share an edge and agree on its normals meet\n"
            "without cracks.\n\n"
            "  --level N          segments per edge (default 4)\n"
            "  --linear-normals   interpolate normals linearly instead of quadratically\n"
            "  --no-normals       write no normals\n"
            CLI_HELP_MEMORY_LIMIT
            "                     (the output's size comes from the level and the triangle count,\n"
            "                     so a level past it is refused once the mesh is read: exit 1)\n"
            CLI_HELP_OUTPUT CLI_HELP_FROM CLI_HELP_TO CLI_HELP_JSON CLI_HELP_QUIET CLI_HELP_OLD_FORMAT_FROM);
}

static int run(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"level", required_argument, 0, 'l'}, {"linear-normals", no_argument, 0, 'L'},
        {"no-normals", no_argument, 0, 'N'},  CLI_LONGOPT_MEMORY_LIMIT,
        CLI_LONGOPT_OUTPUT,
        CLI_LONGOPT_FROM,                     CLI_LONGOPT_TO,
        CLI_LONGOPT_JSON,                     CLI_LONGOPT_QUIET,
        CLI_LONGOPT_OLD_FORMAT,               {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0}};
    geo_pn_options o = geo_pn_options_default();
    o.memory_limit = CLI_MEMORY_LIMIT_DEFAULT;
    cli_io io = {.old_format = CLI_OLD_FORMAT_FROM};
    int c;
    while ((c = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case 'l':
            if (!cli_parse_uint("pn", "--level", optarg, 1, UINT32_MAX - 1, &o.level))
                return CLI_EXIT_USAGE;
            break;
        case 'L': o.linear_normals = true; break;
        case 'N': o.no_normals = true; break;
        case CLI_OPT_MEMORY_LIMIT:
            if (!cli_parse_memory_limit("pn", optarg, &o.memory_limit))
                return CLI_EXIT_USAGE;
            break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("pn", "unknown option");
        }
    }
    geo_mesh *in;
    io.read_memory_limit = o.memory_limit; /* the input counts against the limit too */
    int rc = cli_mesh_filter_read("pn", &io, argc - optind, argv + optind, &in);
    io.input = argv[optind];
    if (rc)
        return rc;
    geo_mesh *out;
    geo_pn_stats st;
    geo_status s = geo_pn_tessellate(in, &o, &out, &st);
    geo_mesh_destroy(in);
    if (s)
        return cli_fail("pn", s);
    rc = cli_mesh_filter_write("pn", &io, out);
    if (rc)
        return rc;
    if (io.json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_int(&j, "triangles_in", st.triangles_in);
        cli_json_int(&j, "level", o.level);
        cli_json_int(&j, "points_evaluated", (long long)st.points_evaluated);
        cli_json_int(&j, "vertices", st.vertices);
        cli_json_int(&j, "faces", st.faces);
        cli_json_number(&j, "seconds", st.seconds);
        cli_json_end(&j);
    }
    if (!io.quiet)
        fprintf(stderr, "geo pn: %u triangles at level %u -> %u vertices, %u triangles -> %s\n", st.triangles_in,
                o.level, st.vertices, st.faces, io.output);
    return CLI_EXIT_OK;
}

/* A low-poly model smoothed: the octahedron with its sphere normals. */
static geo_status octahedron(geo_mesh **out)
{
    static const float v[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    static const uint32_t f[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                     {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    geo_mesh *m;
    geo_status s = geo_mesh_create(NULL, &m);
    for (int i = 0; i < 6 && !s; i++)
        s = geo_mesh_add_vertex(m, v[i][0], v[i][1], v[i][2], NULL);
    if (!s)
        s = geo_mesh_add_faces(m, &f[0][0], 8, 3);
    if (!s)
        s = geo_mesh_enable_attributes(m, GEO_ATTR_NORMAL);
    if (s) {
        geo_mesh_destroy(m);
        return s;
    }
    memcpy(m->normals, m->positions, sizeof v);
    *out = m;
    return GEO_OK;
}

static int demo(const char *dir, FILE *log)
{
    char path[4096];
    geo_mesh *low, *smooth;
    geo_pn_options o = geo_pn_options_default();
    o.level = 12;
    geo_status s = octahedron(&low);
    if (!s)
        s = geo_pn_tessellate(low, &o, &smooth, NULL);
    if (s)
        return cli_fail("pn", s);
    int rc = cli_write_mesh("pn", cli_path(path, sizeof path, dir, "pn_octahedron_low.obj"), NULL, low, NULL);
    if (!rc)
        rc = cli_write_mesh("pn", cli_path(path, sizeof path, dir, "pn_octahedron.obj"), NULL, smooth, NULL);
    geo_mesh_destroy(low);
    geo_mesh_destroy(smooth);
    if (rc)
        return rc;
    fprintf(log, "pn_octahedron_low.obj: the 8-triangle input, normals pointing away from the centre\n");
    fprintf(log, "pn_octahedron.obj: the same 8 triangles as PN triangles at level 12, a rounded closed surface\n");

    /* A coarse teapot (2x2 quads per patch) rounded again by PN triangles. */
    static const cli_demo_want want = {.what = "Newell's teapot", .asset = "teapot.bpt", .shared = "patches/teapot"};
    cli_demo_input in;
    if (!cli_demo_input_load(&want, "pn_teapot_low.obj, pn_teapot.obj", log, &in))
        return CLI_DEMO_MISSING_INPUT;
    geo_patch_set *set;
    s = geo_patch_set_read_memory(in.data, in.size, in.origin, NULL, &set);
    if (s) {
        cli_demo_input_free(&in);
        return cli_fail("pn", s);
    }
    geo_tessellate_options to = geo_tessellate_options_default();
    to.level = 2;
    to.flip = true; /* the tea set's patches face inwards */
    s = geo_patch_set_tessellate(set, &to, &low, NULL);
    geo_patch_set_destroy(set);
    o.level = 6;
    if (!s)
        s = geo_pn_tessellate(low, &o, &smooth, NULL);
    if (s) {
        if (low)
            geo_mesh_destroy(low);
        cli_demo_input_free(&in);
        return cli_fail("pn", s);
    }
    rc = cli_write_mesh("pn", cli_path(path, sizeof path, dir, "pn_teapot_low.obj"), NULL, low, NULL);
    if (!rc)
        rc = cli_write_mesh("pn", cli_path(path, sizeof path, dir, "pn_teapot.obj"), NULL, smooth, NULL);
    if (!rc) {
        fprintf(log, "pn_teapot_low.obj: Newell's teapot (%s) tessellated coarsely (%u triangles)\n", in.origin,
                low->face_count);
        fprintf(log, "pn_teapot.obj: its triangles as PN triangles at level 6 (%u triangles)\n", smooth->face_count);
    }
    cli_demo_input_free(&in);
    geo_mesh_destroy(low);
    geo_mesh_destroy(smooth);
    return rc;
}

const geo_cli_command geo_cli_cmd_pn = {"pn", "smooth a triangle mesh with curved PN triangles", run, demo};
