/* geo csg union|intersection|difference A B -o OUT [--backend bsp|cgal]:
 * constructive solid geometry on closed meshes (solid BSP trees, or CGAL's
 * corefinement as the second backend for cross-checking). */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "geo/bsp.h"
#include "geo/io.h"
#include "geo/mesh.h"

static void usage(FILE *out)
{
    fprintf(out, "Usage: geo csg union|intersection|difference A B -o OUT [--backend bsp|cgal] [--json]\n\n"
                 "Boolean operation on two closed meshes (difference is A minus B). The bsp backend\n"
                 "clips solid BSP trees against each other (csg.js's algorithm), with a tolerance\n"
                 "taken from the smaller operand, then welds the pieces and splits T-junctions so\n"
                 "the result is a closed solid; operands too different in scale for doubles, or\n"
                 "faces too close to tell apart, are refused (exit 1). cgal uses CGAL's exact\n"
                 "corefinement (built only with GEO_WITH_CGAL).\n\n"
                 "  -b, --backend B    bsp (default) or cgal\n"
                 CLI_HELP_OUTPUT CLI_HELP_FROM CLI_HELP_TO
                 CLI_HELP_JSON CLI_HELP_QUIET);
}

static int run(int argc, char **argv)
{
    static const struct option longopts[] = {{"backend", required_argument, 0, 'b'},
                                             CLI_LONGOPT_OUTPUT,
                                             CLI_LONGOPT_FROM,
                                             CLI_LONGOPT_TO,
                                             CLI_LONGOPT_JSON,
                                             CLI_LONGOPT_QUIET,
                                             {"help", no_argument, 0, 'h'},
                                             {0, 0, 0, 0}};
    cli_io io = {0};
    geo_csg_options options;
    memset(&options, 0, sizeof options);
    options.bsp = geo_bsp_options_default();
    int c;
    while ((c = getopt_long(argc, argv, "o:b:jqh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case 'b':
            if (geo_csg_backend_from_name(optarg, &options.backend))
                return cli_usage_error("csg", "--backend: %s", geo_last_error());
            break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("csg", "unknown option");
        }
    }
    if (optind + 3 != argc)
        return cli_usage_error("csg", "expected an operation and two input files");
    const char *output = io.output;
    bool json = io.json, quiet = io.quiet;
    geo_csg_op op;
    if (geo_csg_op_from_name(argv[optind], &op))
        return cli_usage_error("csg", "%s", geo_last_error());
    if (!output)
        return cli_usage_error("csg", "missing -o OUTPUT");
    geo_mesh *a, *b;
    int rc = cli_read_mesh("csg", argv[optind + 1], io.from, quiet || json, &a, NULL);
    if (rc)
        return rc;
    rc = cli_read_mesh("csg", argv[optind + 2], io.from, quiet || json, &b, NULL);
    if (rc) {
        geo_mesh_destroy(a);
        return rc;
    }
    geo_mesh *result;
    geo_csg_stats st;
    geo_status s = geo_csg(op, a, b, &options, &result, &st);
    geo_mesh_destroy(a);
    geo_mesh_destroy(b);
    if (s)
        return cli_fail("csg", s);
    rc = cli_write_mesh("csg", output, io.to, result, NULL);
    geo_mesh_destroy(result);
    if (rc)
        return rc;
    const char *backend = geo_csg_backend_name(options.backend);
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "operation", geo_csg_op_name(op));
        cli_json_string(&j, "backend", backend);
        cli_json_int(&j, "polygons_a", st.polygons_a);
        cli_json_int(&j, "polygons_b", st.polygons_b);
        cli_json_int(&j, "polygons", st.polygons_out);
        cli_json_number(&j, "volume_a", st.volume_a);
        cli_json_number(&j, "volume_b", st.volume_b);
        cli_json_number(&j, "volume", st.volume_out);
        cli_json_number(&j, "seconds", st.seconds);
        cli_json_end(&j);
    }
    if (!quiet)
        fprintf(stderr, "geo csg: %s (%s): %u + %u polygons -> %u, volume %.6g %s %.6g -> %.6g, %.1f ms\n",
                geo_csg_op_name(op), backend, st.polygons_a, st.polygons_b, st.polygons_out, st.volume_a,
                op == GEO_CSG_UNION ? "u" : op == GEO_CSG_INTERSECTION ? "n" : "-", st.volume_b, st.volume_out,
                st.seconds * 1e3);
    return CLI_EXIT_OK;
}

/* A closed box as six quads. */
static geo_status add_box(geo_mesh *m, const float lo[3], const float hi[3])
{
    uint32_t first;
    geo_status s = geo_mesh_add_vertices(m, 8, &first);
    if (s)
        return s;
    for (int i = 0; i < 8; i++)
        for (int k = 0; k < 3; k++)
            m->positions[3 * (first + i) + k] = (i >> k) & 1 ? hi[k] : lo[k];
    static const uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                         {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (int f = 0; f < 6 && !s; f++) {
        uint32_t q[4] = {first + quads[f][0], first + quads[f][1], first + quads[f][2], first + quads[f][3]};
        s = geo_mesh_add_face(m, q, 4);
    }
    return s;
}

/* A UV sphere, closed, faces outward. */
static geo_status add_sphere(geo_mesh *m, const float c[3], float r, int rings, int segments)
{
    uint32_t first;
    uint32_t count = 2 + (uint32_t)(rings - 1) * (uint32_t)segments;
    geo_status s = geo_mesh_add_vertices(m, count, &first);
    if (s)
        return s;
    float *p = m->positions + 3 * (size_t)first;
    p[0] = c[0], p[1] = c[1], p[2] = c[2] + r;
    for (int i = 1; i < rings; i++)
        for (int j = 0; j < segments; j++) {
            double th = 3.14159265358979323846 * i / rings, ph = 2 * 3.14159265358979323846 * j / segments;
            float *q = p + 3 * (1 + (i - 1) * segments + j);
            q[0] = c[0] + r * (float)(sin(th) * cos(ph));
            q[1] = c[1] + r * (float)(sin(th) * sin(ph));
            q[2] = c[2] + r * (float)cos(th);
        }
    uint32_t south = first + count - 1;
    p[3 * (count - 1)] = c[0], p[3 * (count - 1) + 1] = c[1], p[3 * (count - 1) + 2] = c[2] - r;
    for (int j = 0; j < segments && !s; j++) {
        uint32_t a = first + 1 + (uint32_t)j, b = first + 1 + (uint32_t)((j + 1) % segments);
        uint32_t t[3] = {first, a, b};
        s = geo_mesh_add_face(m, t, 3);
    }
    for (int i = 1; i + 1 < rings && !s; i++)
        for (int j = 0; j < segments && !s; j++) {
            uint32_t a = first + 1 + (uint32_t)((i - 1) * segments + j);
            uint32_t b = first + 1 + (uint32_t)((i - 1) * segments + (j + 1) % segments);
            uint32_t q[4] = {a, a + (uint32_t)segments, b + (uint32_t)segments, b};
            s = geo_mesh_add_face(m, q, 4);
        }
    for (int j = 0; j < segments && !s; j++) {
        uint32_t a = first + 1 + (uint32_t)((rings - 2) * segments + j);
        uint32_t b = first + 1 + (uint32_t)((rings - 2) * segments + (j + 1) % segments);
        uint32_t t[3] = {a, south, b};
        s = geo_mesh_add_face(m, t, 3);
    }
    return s;
}

/* Demo: the classic csg.js picture — a cube minus a sphere, and their
 * intersection. */
static int demo(const char *dir, FILE *log)
{
    geo_mesh *cube, *sphere;
    geo_status s = geo_mesh_create(NULL, &cube);
    if (!s)
        s = geo_mesh_create(NULL, &sphere);
    float lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1}, c[3] = {0, 0, 0};
    if (!s)
        s = add_box(cube, lo, hi);
    if (!s)
        s = add_sphere(sphere, c, 1.3f, 12, 24);
    if (s)
        return cli_fail("csg", s);
    const geo_csg_op ops[] = {GEO_CSG_DIFFERENCE, GEO_CSG_INTERSECTION};
    int rc = CLI_EXIT_OK;
    for (int k = 0; k < 2 && !rc; k++) {
        geo_mesh *out;
        geo_csg_stats st;
        s = geo_csg(ops[k], cube, sphere, NULL, &out, &st);
        if (s) {
            rc = cli_fail("csg", s);
            break;
        }
        char name[64], path[4096];
        snprintf(name, sizeof name, "csg-cube-%s-sphere.obj", geo_csg_op_name(ops[k]));
        rc = cli_write_mesh("csg", cli_path(path, sizeof path, dir, name), NULL, out, NULL);
        geo_mesh_destroy(out);
        if (!rc)
            fprintf(log, "  %s: cube %s sphere by solid BSP trees, %u polygons, volume %.4f\n", name,
                    geo_csg_op_name(ops[k]), st.polygons_out, st.volume_out);
    }
    geo_mesh_destroy(cube);
    geo_mesh_destroy(sphere);
    return rc;
}

const geo_cli_command geo_cli_cmd_csg = {"csg", "union, intersection, difference of closed meshes (BSP or CGAL)", run,
                                         demo};
