/* geo tessellate: bicubic Bézier patches (.bpt or Newell's teaset format) to a mesh (book §8.12, §8.14). */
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

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo tessellate PATCHES [--level N | --tolerance T] [options] -o OUT\n\n"
            "Tessellates bicubic Bézier patches read from PATCHES (.bpt, or Newell's indexed teaset\n"
            "format) into a watertight mesh: shared patch edges get bit-identical, welded vertices.\n\n"
            "  --level N          N x N quads per patch (default 8), by forward differencing\n"
            "  --tolerance T      adaptive: steps per patch direction from a flatness bound so the\n"
            "                     triangles stay within T of the surface (--level then caps them)\n"
            "  --method M         fd (default) | casteljau | bernstein | horner\n"
            "  --flip             reverse winding and normals (Newell's tea set faces inwards)\n"
            "  --quads            quads instead of triangles\n"
            "  --no-normals       no vertex normals\n"
            "  --uvs              per-patch (u, v) texture coordinates\n"
            CLI_HELP_MEMORY_LIMIT
            "                     (the output's size comes from the level and the patch count,\n"
            "                     so a level past it is refused once the patches are read: exit 1)\n"
            CLI_HELP_OUTPUT CLI_HELP_TO CLI_HELP_JSON CLI_HELP_QUIET);
}

static int write_stats(const char *in, const geo_tessellate_stats *st, uint32_t patches, bool json, bool quiet,
                       const char *out)
{
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "input", in);
        cli_json_int(&j, "patches", patches);
        cli_json_int(&j, "points_evaluated", (long long)st->points_evaluated);
        cli_json_int(&j, "vertices", st->vertices);
        cli_json_int(&j, "faces", st->faces);
        cli_json_int(&j, "degenerate_faces_dropped", st->degenerate_faces_dropped);
        cli_json_int(&j, "degenerate_normals", st->degenerate_normals);
        cli_json_int(&j, "min_steps", st->min_steps);
        cli_json_int(&j, "max_steps", st->max_steps);
        cli_json_number(&j, "seconds", st->seconds);
        cli_json_end(&j);
    }
    if (!quiet)
        fprintf(stderr, "geo tessellate: %u patches, %u..%u steps -> %u vertices, %u faces -> %s\n", patches,
                st->min_steps, st->max_steps, st->vertices, st->faces, out);
    return CLI_EXIT_OK;
}

static int run(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"level", required_argument, 0, 'l'}, {"tolerance", required_argument, 0, 't'},
        {"method", required_argument, 0, 'm'}, {"flip", no_argument, 0, 'F'},
        {"quads", no_argument, 0, 'Q'},        {"no-normals", no_argument, 0, 'N'},
        {"uvs", no_argument, 0, 'u'},          CLI_LONGOPT_MEMORY_LIMIT,
        CLI_LONGOPT_OUTPUT,
        CLI_LONGOPT_TO,                        CLI_LONGOPT_JSON,
        CLI_LONGOPT_QUIET,                     {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0}};
    geo_tessellate_options o = geo_tessellate_options_default();
    o.level = 8;
    o.memory_limit = CLI_MEMORY_LIMIT_DEFAULT;
    bool have_level = false;
    cli_io io = {0};
    float tol = 0;
    int c;
    while ((c = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case 'l':
            /* the limits on the output are checked by the library, from its estimate */
            if (!cli_parse_uint("tessellate", "--level", optarg, 1, UINT32_MAX - 1, &o.level))
                return CLI_EXIT_USAGE;
            have_level = true;
            break;
        case 't':
            if (!cli_parse_float("tessellate", "--tolerance", optarg, &tol))
                return CLI_EXIT_USAGE;
            if (!(tol > 0))
                return cli_usage_error("tessellate", "--tolerance must be positive");
            o.tolerance = tol;
            break;
        case 'm':
            if (geo_eval_method_from_name(optarg, &o.method))
                return cli_usage_error("tessellate", "--method: %s", geo_last_error());
            break;
        case 'F': o.flip = true; break;
        case 'Q': o.quads = true; break;
        case 'N': o.no_normals = true; break;
        case 'u': o.uvs = true; break;
        case CLI_OPT_MEMORY_LIMIT:
            if (!cli_parse_memory_limit("tessellate", optarg, &o.memory_limit))
                return CLI_EXIT_USAGE;
            break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("tessellate", "unknown option");
        }
    }
    const char *out_path = io.output;
    bool json = io.json, quiet = io.quiet;
    if (optind + 1 != argc)
        return cli_usage_error("tessellate", "expected exactly one input file");
    if (!out_path)
        return cli_usage_error("tessellate", "-o is required");
    if (o.tolerance > 0 && !have_level)
        o.level = 0; /* adaptive: default cap */
    const char *in = argv[optind];
    geo_patch_set *set;
    geo_status s = geo_patch_set_read(in, NULL, &set);
    if (s)
        return cli_fail("tessellate", s);
    geo_mesh *mesh;
    geo_tessellate_stats st;
    s = geo_patch_set_tessellate(set, &o, &mesh, &st);
    uint32_t patches = set->patch_count;
    geo_patch_set_destroy(set);
    if (s)
        return cli_fail("tessellate", s);
    int rc = cli_write_mesh("tessellate", out_path, io.to, mesh, NULL);
    geo_mesh_destroy(mesh);
    if (rc)
        return rc;
    return write_stats(in, &st, patches, json, quiet, out_path);
}

/* Writes one tessellation of `set` into DIR/NAME and describes it; returns an exit code. */
static int write_tessellation(const char *dir, const char *name, const geo_patch_set *set,
                              const geo_tessellate_options *o, geo_tessellate_stats *st)
{
    geo_mesh *mesh;
    geo_status s = geo_patch_set_tessellate(set, o, &mesh, st);
    if (s)
        return cli_fail("tessellate", s);
    char path[4096];
    int rc = cli_write_mesh("tessellate", cli_path(path, sizeof path, dir, name), NULL, mesh, NULL);
    geo_mesh_destroy(mesh);
    return rc;
}

/* `geo demo`: Newell's tea set from the project's data/, by forward
 * differencing (§8.14), and the teapot again adaptively. */
static int demo(const char *dir, FILE *log)
{
    static const struct {
        const char *obj, *adaptive;
        cli_demo_want want;
    } pieces[] = {
        {"teapot.obj", "teapot_adaptive.obj",
         {.what = "Newell's teapot", .asset = "teapot.bpt", .shared = "patches/teapot"}},
        {"teacup.obj", NULL, {.what = "Newell's teacup", .asset = "teacup.bpt", .shared = "patches/teacup"}},
        {"teaspoon.obj", NULL, {.what = "Newell's teaspoon", .asset = "teaspoon.bpt", .shared = "patches/teaspoon"}},
    };
    int missing = 0;
    for (size_t i = 0; i < sizeof pieces / sizeof pieces[0]; i++) {
        cli_demo_input in;
        char outputs[128];
        snprintf(outputs, sizeof outputs, "%s%s%s", pieces[i].obj, pieces[i].adaptive ? ", " : "",
                 pieces[i].adaptive ? pieces[i].adaptive : "");
        if (!cli_demo_input_load(&pieces[i].want, outputs, log, &in)) {
            missing++;
            continue;
        }
        geo_patch_set *set;
        geo_status s = geo_patch_set_read_memory(in.data, in.size, in.origin, NULL, &set);
        if (s) {
            cli_demo_input_free(&in);
            return cli_fail("tessellate", s);
        }
        geo_tessellate_options o = geo_tessellate_options_default();
        o.level = 16;
        o.flip = true; /* the tea set's patches face inwards */
        geo_tessellate_stats st;
        int rc = write_tessellation(dir, pieces[i].obj, set, &o, &st);
        if (!rc)
            fprintf(log, "%s: %s (%s), %u patches at 16x16 by forward differencing, welded (%u vertices, %u triangles)\n",
                    pieces[i].obj, pieces[i].want.what, in.origin, set->patch_count, st.vertices, st.faces);
        if (!rc && pieces[i].adaptive) {
            o.level = 0;
            o.tolerance = 2e-3;
            rc = write_tessellation(dir, pieces[i].adaptive, set, &o, &st);
            if (!rc)
                fprintf(log, "%s: the same, adaptive within %g, %u..%u steps per patch direction (%u triangles)\n",
                        pieces[i].adaptive, o.tolerance, st.min_steps, st.max_steps, st.faces);
        }
        geo_patch_set_destroy(set);
        cli_demo_input_free(&in);
        if (rc)
            return rc;
    }
    return missing ? CLI_DEMO_MISSING_INPUT : CLI_EXIT_OK;
}

const geo_cli_command geo_cli_cmd_tessellate = {"tessellate", "tessellate Bézier patches (.bpt, teaset) into a watertight mesh",
                                                run, demo};
