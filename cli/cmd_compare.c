/* geo compare A B: surface distances between two meshes. */
#include <getopt.h>
#include <stdio.h>

#include "cli.h"
#include "geo/compare.h"
#include "geo/io.h"

static void usage(FILE *out)
{
    fprintf(out, "Usage: geo compare A B [--samples N] [--seed S] [--threads N] [--json]\n\n"
                 "Symmetric Hausdorff, mean and RMS distance between the surfaces of A and B, by\n"
                 "dense area-proportional sampling (plus every vertex) and an AABB tree; figures\n"
                 "also relative to A's bounding-box diagonal. Flips count the faces of B whose\n"
                 "normal points against the nearest face of A.\n\n"
                 "  --samples N        samples per surface (default 1000000)\n"
                 "  --seed S           sampling seed (default 0)\n"
                 CLI_HELP_THREADS CLI_HELP_FROM CLI_HELP_JSON CLI_HELP_QUIET);
}

static int run(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"samples", required_argument, 0, 'n'}, {"seed", required_argument, 0, 's'},
        CLI_LONGOPT_THREADS, CLI_LONGOPT_FROM, CLI_LONGOPT_JSON, CLI_LONGOPT_QUIET, {"help", no_argument, 0, 'h'},
        {0, 0, 0, 0}};
    geo_compare_options o = geo_compare_options_default();
    cli_io io = {0};
    if (!cli_threads_default("compare", &o.threads))
        return CLI_EXIT_USAGE;
    int c;
    while ((c = getopt_long(argc, argv, "n:s:jqh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case 'n':
            if (!cli_parse_uint("compare", "--samples", optarg, 1, 100000000, &o.samples))
                return CLI_EXIT_USAGE;
            break;
        case 's': {
            uint32_t seed;
            if (!cli_parse_uint("compare", "--seed", optarg, 0, UINT32_MAX, &seed))
                return CLI_EXIT_USAGE;
            o.seed = seed;
            break;
        }
        case CLI_OPT_THREADS:
            if (!cli_parse_threads("compare", optarg, &o.threads))
                return CLI_EXIT_USAGE;
            break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("compare", "unknown option");
        }
    }
    if (optind + 2 != argc)
        return cli_usage_error("compare", "expected two mesh files");
    bool json = io.json, quiet = io.quiet;
    geo_mesh *a, *b;
    int rc = cli_read_mesh("compare", argv[optind], io.from, quiet || json, &a, NULL);
    if (rc)
        return rc;
    rc = cli_read_mesh("compare", argv[optind + 1], io.from, quiet || json, &b, NULL);
    if (rc) {
        geo_mesh_destroy(a);
        return rc;
    }
    geo_compare_stats st;
    geo_status s = geo_mesh_compare(a, b, &o, &st);
    geo_mesh_destroy(a);
    geo_mesh_destroy(b);
    if (s)
        return cli_fail("compare", s);
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_number(&j, "hausdorff", st.hausdorff);
        cli_json_number(&j, "hausdorff_a_to_b", st.hausdorff_a_to_b);
        cli_json_number(&j, "hausdorff_b_to_a", st.hausdorff_b_to_a);
        cli_json_number(&j, "mean", st.mean);
        cli_json_number(&j, "rms", st.rms);
        cli_json_number(&j, "diag", st.diag);
        cli_json_number(&j, "hausdorff_rel", st.hausdorff_rel);
        cli_json_number(&j, "mean_rel", st.mean_rel);
        cli_json_number(&j, "rms_rel", st.rms_rel);
        cli_json_int(&j, "flips", st.flips);
        cli_json_bool(&j, "manifold_a", st.manifold_a);
        cli_json_bool(&j, "manifold_b", st.manifold_b);
        cli_json_int(&j, "samples_a", st.samples_a);
        cli_json_int(&j, "samples_b", st.samples_b);
        cli_json_number(&j, "seconds", st.seconds);
        cli_json_end(&j);
    } else {
        printf("hausdorff %.6g (%.6g of the diagonal; A->B %.6g, B->A %.6g)\n", st.hausdorff, st.hausdorff_rel,
               st.hausdorff_a_to_b, st.hausdorff_b_to_a);
        printf("mean      %.6g (%.6g)\nrms       %.6g (%.6g)\n", st.mean, st.mean_rel, st.rms, st.rms_rel);
        printf("flips     %u\nmanifold  A %s, B %s\n", st.flips, st.manifold_a ? "yes" : "no",
               st.manifold_b ? "yes" : "no");
    }
    return CLI_EXIT_OK;
}

const geo_cli_command geo_cli_cmd_compare = {"compare", "Hausdorff / mean / RMS distance between two meshes", run,
                                             NULL};
