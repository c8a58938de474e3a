/* geo bsp IN [--strategy first|random|balanced] [--seed S] [--json]
 * geo bsp IN --eye X,Y,Z -o OUT: builds a BSP tree (book §12.5) and prints
 * its statistics, or writes the fragments in back-to-front order. */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "geo/bsp.h"
#include "geo/io.h"
#include "geo/mesh.h"

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo bsp IN [--strategy first|random|balanced] [--seed S] [--json]\n"
            "       geo bsp IN --eye X,Y,Z -o OUT [--front-to-back]\n\n"
            "Builds a BSP tree of the mesh's polygons and prints nodes, fragments, splits,\n"
            "growth (fragments / polygons), depths and build time. With --eye and -o, writes the\n"
            "fragments in drawing order for that eye point (painter's algorithm, back to front).\n\n"
            "  -s, --strategy S   splitter choice: balanced (default: splits x %g + |front - back|\n"
            "                     over %d sampled candidates), first (the book's), random\n"
            "  --seed S           seed for random and balanced (default 0)\n"
            "  --candidates K     balanced: candidates per node\n"
            "  --eye X,Y,Z        eye point for the drawing order\n"
            "  --front-to-back    reverse the order\n"
            CLI_HELP_MEMORY_LIMIT
            "                     (the tree's growth depends on the input: stops with exit 1)\n"
            "  -o, --output OUT   write the ordered fragments (needs --eye)\n"
            CLI_HELP_FROM CLI_HELP_TO CLI_HELP_JSON CLI_HELP_QUIET CLI_HELP_OLD_FORMAT_FROM,
            (double)GEO_BSP_DEFAULT_SPLIT_WEIGHT, GEO_BSP_DEFAULT_CANDIDATES);
}

static int run(int argc, char **argv)
{
    enum { OPT_SEED = 256, OPT_EYE, OPT_F2B, OPT_CANDIDATES };
    static const struct option longopts[] = {{"strategy", required_argument, 0, 's'},
                                             {"seed", required_argument, 0, OPT_SEED},
                                             {"candidates", required_argument, 0, OPT_CANDIDATES},
                                             {"eye", required_argument, 0, OPT_EYE},
                                             {"front-to-back", no_argument, 0, OPT_F2B},
                                             CLI_LONGOPT_MEMORY_LIMIT,
                                             CLI_LONGOPT_OUTPUT,
                                             CLI_LONGOPT_FROM,
                                             CLI_LONGOPT_TO,
                                             CLI_LONGOPT_JSON,
                                             CLI_LONGOPT_QUIET,
                                             CLI_LONGOPT_OLD_FORMAT,
                                             {"help", no_argument, 0, 'h'},
                                             {0, 0, 0, 0}};
    geo_bsp_options options = geo_bsp_options_default();
    cli_io io = {.old_format = CLI_OLD_FORMAT_FROM};
    bool have_eye = false, f2b = false;
    float eye[3] = {0, 0, 0};
    uint32_t value;
    int c;
    while ((c = getopt_long(argc, argv, "s:o:f:jqh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case 's':
            if (geo_bsp_strategy_from_name(optarg, &options.strategy))
                return cli_usage_error("bsp", "--strategy: %s", geo_last_error());
            break;
        case OPT_SEED:
            if (!cli_parse_uint("bsp", "--seed", optarg, 0, UINT32_MAX, &value))
                return CLI_EXIT_USAGE;
            options.seed = value;
            break;
        case OPT_CANDIDATES:
            if (!cli_parse_uint("bsp", "--candidates", optarg, 1, 100000, &options.candidates))
                return CLI_EXIT_USAGE;
            break;
        case CLI_OPT_MEMORY_LIMIT:
            if (!cli_parse_memory_limit("bsp", optarg, &options.memory_limit))
                return CLI_EXIT_USAGE;
            break;
        case OPT_EYE:
            if (!cli_parse_vec3("bsp", "--eye", optarg, eye))
                return CLI_EXIT_USAGE;
            have_eye = true;
            break;
        case OPT_F2B: f2b = true; break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("bsp", "unknown option");
        }
    }
    if (optind + 1 != argc)
        return cli_usage_error("bsp", "expected exactly one input file");
    const char *output = io.output;
    bool json = io.json, quiet = io.quiet;
    if (output && !have_eye)
        return cli_usage_error("bsp", "-o needs --eye X,Y,Z (the drawing order depends on it)");
    const char *input = argv[optind];
    geo_mesh *mesh;
    int rc = cli_read_mesh("bsp", input, io.from, quiet || json, &mesh, NULL);
    if (rc)
        return rc;
    geo_bsp *bsp;
    geo_bsp_stats st;
    geo_status s = geo_bsp_build(mesh, &options, &bsp, &st);
    geo_mesh_destroy(mesh);
    if (s)
        return cli_fail("bsp", s);
    if (output) {
        uint32_t n = geo_bsp_fragment_count(bsp), count;
        uint32_t *order = malloc(((size_t)n + 1) * sizeof *order);
        if (!order) {
            geo_bsp_destroy(bsp);
            fprintf(stderr, "geo bsp: out of memory\n");
            return CLI_EXIT_DATA;
        }
        double e[3] = {eye[0], eye[1], eye[2]};
        s = geo_bsp_order(bsp, e, f2b, NULL, order, &count);
        geo_mesh *frags = NULL;
        if (!s)
            s = geo_bsp_fragments_mesh(bsp, order, count, &frags);
        free(order);
        if (s) {
            geo_bsp_destroy(bsp);
            return cli_fail("bsp", s);
        }
        rc = cli_write_mesh("bsp", output, io.to, frags, NULL);
        geo_mesh_destroy(frags);
        if (rc) {
            geo_bsp_destroy(bsp);
            return rc;
        }
    }
    geo_bsp_destroy(bsp);
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "input", input);
        cli_json_string(&j, "strategy", geo_bsp_strategy_name(options.strategy));
        cli_json_int(&j, "seed", (long long)options.seed);
        cli_json_int(&j, "polygons", st.input_polygons);
        cli_json_int(&j, "degenerate", st.degenerate);
        cli_json_int(&j, "nonplanar", st.nonplanar);
        cli_json_int(&j, "nodes", st.nodes);
        cli_json_int(&j, "fragments", st.fragments);
        cli_json_int(&j, "splits", st.splits);
        cli_json_number(&j, "growth", st.growth);
        cli_json_int(&j, "max_depth", st.max_depth);
        cli_json_number(&j, "mean_leaf_depth", st.mean_leaf_depth);
        cli_json_int(&j, "memory_bytes", (long long)st.memory_bytes);
        cli_json_number(&j, "seconds", st.seconds);
        cli_json_end(&j);
    }
    if (!quiet)
        fprintf(stderr,
                "geo bsp: %s: %u polygons -> %u fragments (growth %.3f, %u splits), %u nodes, depth max %u "
                "mean leaf %.1f, %.1f ms (%s)\n",
                input, st.input_polygons, st.fragments, st.growth, st.splits, st.nodes, st.max_depth,
                st.mean_leaf_depth, st.seconds * 1e3, geo_bsp_strategy_name(options.strategy));
    if (!quiet && st.nonplanar)
        fprintf(stderr, "geo bsp: warning: %u non-planar polygons triangulated first\n", st.nonplanar);
    if (!quiet && st.degenerate)
        fprintf(stderr, "geo bsp: warning: %u degenerate polygons dropped\n", st.degenerate);
    return CLI_EXIT_OK;
}

const geo_cli_command geo_cli_cmd_bsp = {"bsp", "BSP tree statistics and back-to-front fragment order", run, NULL};
