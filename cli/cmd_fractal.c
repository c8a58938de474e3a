/* geo fractal: Koch curves, graftal trees, Mandelbrot and Julia sets (§9.1-9.5),
 * and the box-counting dimension of a curve or an image (§9.3). */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "cli.h"
#include "geo/fractal.h"
#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/raster.h"

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo fractal koch|snowflake|tree|mandelbrot|julia [options] -o OUT\n"
            "       geo fractal dimension IN.(svg|obj|png|pgm) [--invert] [--json]\n\n"
            "  koch, snowflake   Koch curve / snowflake polyline (-o .obj or .svg)\n"
            "  tree              branching tree with leaves as a mesh (-o .obj, .ply, ...)\n"
            "  mandelbrot, julia escape-time images (-o .png or .ppm)\n"
            "  dimension         box-counting dimension of a polyline (svg, obj) or of the\n"
            "                    dark pixels of an image (--invert: light pixels)\n\n"
            "  --depth D          koch: recursion depth (default 5, at most 10); tree: levels (default 6)\n"
            "  --seed S           tree: random seed (default 1)\n"
            "  --branches B       tree: children per branch (default 3)\n"
            "  --spread DEG       tree: branching angle (default 32)\n"
            "  --randomness R     tree: jitter 0..1 (default 0.3; 0 = exactly self-similar)\n"
            "  --no-leaves        tree: no leaves on the last level\n"
            "  --size WxH         sets: image size (default 800x600)\n"
            "  --iterations N     sets: maximum iterations (default 256)\n"
            "  --center X,Y       sets: view centre   --scale W  view width\n"
            "  --c RE,IM          julia: the constant (default 0,1 as in the book's Figure 95)\n"
            CLI_HELP_MEMORY_LIMIT
            "                     (the output's size comes from the options alone: exit 2)\n"
            "  -o, --output OUT   output file (mesh, .svg or image, by the extension)\n"
            CLI_HELP_FROM CLI_HELP_TO CLI_HELP_JSON CLI_HELP_QUIET
            "--from reads the dimension's input as a mesh whatever its extension; --to writes\n"
            "koch and tree as a mesh in that format.\n");
}

typedef struct fractal_args {
    uint32_t depth, seed, branches, width, height, iterations;
    float spread, randomness;
    bool have_randomness, no_leaves, invert, json, quiet, have_c;
    double center[2], scale, c[2];
    bool have_center;
    const char *output;
    const char *from, *to; /* NULL: by the extension */
    uint64_t memory_limit; /* 0: the library's default */
} fractal_args;

static bool parse_pair(const char *opt, const char *text, double out[2])
{
    char *end;
    out[0] = strtod(text, &end);
    if (end == text || *end != ',')
        return cli_usage_error("fractal", "%s: expected A,B, got '%s'", opt, text), false;
    const char *q = end + 1;
    out[1] = strtod(q, &end);
    if (end == q || *end || !isfinite(out[0]) || !isfinite(out[1]))
        return cli_usage_error("fractal", "%s: expected A,B, got '%s'", opt, text), false;
    return true;
}

static bool has_ext(const char *path, const char *ext)
{
    const char *dot = strrchr(path, '.');
    return dot && !strcasecmp(dot + 1, ext);
}

static int write_lines(const char *path, const char *to, const geo_mesh *m)
{
    if (!to && has_ext(path, "svg")) {
        geo_status s = geo_polylines_write_svg(path, m);
        return s ? cli_fail("fractal", s) : CLI_EXIT_OK;
    }
    return cli_write_mesh("fractal", path, to, m, NULL);
}

static int run_koch(const fractal_args *a, bool snowflake)
{
    geo_mesh *m;
    geo_status s = geo_fractal_koch(a->depth ? a->depth : 5, snowflake, &m);
    if (s)
        return cli_fail("fractal", s);
    int rc = write_lines(a->output, a->to, m);
    if (!rc && a->json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "fractal", snowflake ? "snowflake" : "koch");
        cli_json_int(&j, "depth", a->depth ? a->depth : 5);
        cli_json_int(&j, "vertices", m->vertex_count);
        cli_json_int(&j, "segments", m->line_offsets[1] - 1);
        cli_json_number(&j, "dimension_theory", log(4.0) / log(3.0));
        cli_json_end(&j);
    } else if (!rc && !a->quiet) {
        fprintf(stderr, "geo fractal: %s depth %u, %u segments -> %s\n", snowflake ? "snowflake" : "koch",
                a->depth ? a->depth : 5, m->line_offsets[1] - 1, a->output);
    }
    geo_mesh_destroy(m);
    return rc;
}

static void tree_options(const fractal_args *a, geo_tree_options *o)
{
    memset(o, 0, sizeof *o);
    o->depth = a->depth;
    o->seed = a->seed;
    o->branches = a->branches;
    o->spread_degrees = a->spread;
    o->randomness = a->have_randomness ? (a->randomness == 0.0f ? -1.0f : a->randomness) : 0.0f;
    o->no_leaves = a->no_leaves;
    o->memory_limit = a->memory_limit;
}

static int run_tree(const fractal_args *a)
{
    geo_tree_options o;
    tree_options(a, &o);
    geo_mesh *m;
    geo_tree_stats st;
    geo_status s = geo_fractal_tree(&o, &m, &st);
    if (s)
        return cli_fail("fractal", s);
    int rc = cli_write_mesh("fractal", a->output, a->to, m, NULL);
    if (!rc && a->json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "fractal", "tree");
        cli_json_int(&j, "branches", st.branches);
        cli_json_int(&j, "leaves", st.leaves);
        cli_json_int(&j, "vertices", m->vertex_count);
        cli_json_int(&j, "triangles", m->face_count);
        cli_json_end(&j);
    } else if (!rc && !a->quiet) {
        fprintf(stderr, "geo fractal: tree with %u branches and %u leaves, %u triangles -> %s\n", st.branches,
                st.leaves, m->face_count, a->output);
    }
    geo_mesh_destroy(m);
    return rc;
}

static void escape_options(const fractal_args *a, bool julia, geo_escape_options *o)
{
    memset(o, 0, sizeof *o);
    o->width = a->width;
    o->height = a->height;
    o->max_iterations = a->iterations;
    o->julia = julia;
    o->scale = a->scale;
    if (a->have_center) {
        o->center[0] = a->center[0];
        o->center[1] = a->center[1];
        if (o->scale == 0.0)
            o->scale = julia ? 3.2 : 3.5;
    }
    o->c[0] = a->have_c ? a->c[0] : 0.0;
    o->c[1] = a->have_c ? a->c[1] : 1.0;
    o->memory_limit = a->memory_limit;
}

static int run_escape(const fractal_args *a, bool julia)
{
    geo_escape_options o;
    escape_options(a, julia, &o);
    geo_image *im;
    geo_escape_stats st;
    geo_status s = geo_fractal_escape(&o, &im, &st);
    if (s)
        return cli_fail("fractal", s);
    s = geo_image_write(a->output, im, GEO_IMAGE_AUTO);
    int rc = s ? cli_fail("fractal", s) : CLI_EXIT_OK;
    if (!rc && a->json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "fractal", julia ? "julia" : "mandelbrot");
        cli_json_int(&j, "width", im->width);
        cli_json_int(&j, "height", im->height);
        cli_json_number(&j, "inside_fraction", st.inside_fraction);
        cli_json_end(&j);
    } else if (!rc && !a->quiet) {
        fprintf(stderr, "geo fractal: %s %ux%u, %.1f%% inside -> %s\n", julia ? "julia" : "mandelbrot", im->width,
                im->height, 100.0 * st.inside_fraction, a->output);
    }
    geo_image_destroy(im);
    return rc;
}

static int run_dimension(const fractal_args *a, const char *path)
{
    geo_dimension_stats st;
    geo_status s;
    if (!a->from && has_ext(path, "svg")) {
        geo_mesh *m;
        s = geo_polylines_read_svg(path, &m);
        if (!s) {
            s = geo_fractal_dimension_lines(m, &st);
            geo_mesh_destroy(m);
        }
    } else if (!a->from &&
               (has_ext(path, "png") || has_ext(path, "pgm") || has_ext(path, "ppm") || has_ext(path, "pfm"))) {
        geo_image *im;
        s = geo_image_read(path, a->memory_limit, &im);
        if (!s) {
            s = geo_fractal_dimension_image(im, a->invert, &st);
            geo_image_destroy(im);
        }
    } else {
        geo_mesh *m;
        int rc = cli_read_mesh_within("fractal", path, a->from, a->quiet || a->json, a->memory_limit, &m, NULL);
        if (rc)
            return rc;
        s = geo_fractal_dimension_lines(m, &st);
        geo_mesh_destroy(m);
    }
    if (s)
        return cli_fail("fractal", s);
    if (a->json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "file", path);
        cli_json_number(&j, "dimension", st.dimension);
        cli_json_int(&j, "scales", st.scales);
        cli_json_number(&j, "smallest_box", st.smallest_box);
        cli_json_number(&j, "largest_box", st.largest_box);
        cli_json_end(&j);
    } else {
        printf("%s: box-counting dimension %.4f (%u box sizes, %g to %g)\n", path, st.dimension, st.scales,
               st.largest_box, st.smallest_box);
    }
    return CLI_EXIT_OK;
}

static int run(int argc, char **argv)
{
    enum { O_DEPTH = 256, O_SEED, O_BRANCHES, O_SPREAD, O_RANDOM, O_NOLEAVES, O_SIZE, O_ITER, O_CENTER, O_SCALE,
           O_C, O_INVERT };
    static const struct option longopts[] = {
        {"depth", required_argument, 0, O_DEPTH},       {"seed", required_argument, 0, O_SEED},
        {"branches", required_argument, 0, O_BRANCHES}, {"spread", required_argument, 0, O_SPREAD},
        {"randomness", required_argument, 0, O_RANDOM}, {"no-leaves", no_argument, 0, O_NOLEAVES},
        {"size", required_argument, 0, O_SIZE},         {"iterations", required_argument, 0, O_ITER},
        {"center", required_argument, 0, O_CENTER},     {"scale", required_argument, 0, O_SCALE},
        {"c", required_argument, 0, O_C},               {"invert", no_argument, 0, O_INVERT},
        CLI_LONGOPT_OUTPUT,                             CLI_LONGOPT_FROM,
        CLI_LONGOPT_TO,                                 CLI_LONGOPT_JSON,
        CLI_LONGOPT_QUIET,                              CLI_LONGOPT_MEMORY_LIMIT,
        {"help", no_argument, 0, 'h'},                  {0, 0, 0, 0}};
    fractal_args a;
    memset(&a, 0, sizeof a);
    a.seed = 1;
    a.memory_limit = CLI_MEMORY_LIMIT_DEFAULT;
    cli_io io = {0};
    const char *cmd = "fractal";
    int c;
    while ((c = getopt_long(argc, argv, "o:jqh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case O_DEPTH:
            if (!cli_parse_uint(cmd, "--depth", optarg, 0, 12, &a.depth))
                return CLI_EXIT_USAGE;
            break;
        case O_SEED:
            if (!cli_parse_uint(cmd, "--seed", optarg, 0, UINT32_MAX, &a.seed))
                return CLI_EXIT_USAGE;
            break;
        case O_BRANCHES:
            if (!cli_parse_uint(cmd, "--branches", optarg, 1, 8, &a.branches))
                return CLI_EXIT_USAGE;
            break;
        case O_SPREAD:
            if (!cli_parse_float(cmd, "--spread", optarg, &a.spread))
                return CLI_EXIT_USAGE;
            if (!(a.spread > 0.0f && a.spread < 180.0f))
                return cli_usage_error(cmd, "--spread: expected degrees in (0, 180), got '%s'", optarg);
            break;
        case O_RANDOM:
            if (!cli_parse_float(cmd, "--randomness", optarg, &a.randomness))
                return CLI_EXIT_USAGE;
            if (!(a.randomness >= 0.0f && a.randomness <= 1.0f))
                return cli_usage_error(cmd, "--randomness: expected 0..1, got '%s'", optarg);
            a.have_randomness = true;
            break;
        case O_NOLEAVES: a.no_leaves = true; break;
        case O_SIZE: {
            unsigned w, h;
            char extra;
            if (sscanf(optarg, "%ux%u%c", &w, &h, &extra) != 2 || w < 1 || h < 1 || w > 16384 || h > 16384)
                return cli_usage_error(cmd, "--size: expected WxH up to 16384x16384, got '%s'", optarg);
            a.width = w;
            a.height = h;
            break;
        }
        case O_ITER:
            if (!cli_parse_uint(cmd, "--iterations", optarg, 1, 1000000, &a.iterations))
                return CLI_EXIT_USAGE;
            break;
        case O_CENTER:
            if (!parse_pair("--center", optarg, a.center))
                return CLI_EXIT_USAGE;
            a.have_center = true;
            break;
        case O_SCALE: {
            float s;
            if (!cli_parse_float(cmd, "--scale", optarg, &s))
                return CLI_EXIT_USAGE;
            if (!(s > 0.0f))
                return cli_usage_error(cmd, "--scale: expected a positive width, got '%s'", optarg);
            a.scale = s;
            break;
        }
        case O_C:
            if (!parse_pair("--c", optarg, a.c))
                return CLI_EXIT_USAGE;
            a.have_c = true;
            break;
        case O_INVERT: a.invert = true; break;
        case CLI_OPT_MEMORY_LIMIT:
            if (!cli_parse_memory_limit(cmd, optarg, &a.memory_limit))
                return CLI_EXIT_USAGE;
            break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error(cmd, "unknown option");
        }
    }
    a.output = io.output;
    a.from = io.from;
    a.to = io.to;
    a.json = io.json;
    a.quiet = io.quiet;
    if (optind >= argc)
        return cli_usage_error(cmd, "expected koch, snowflake, tree, mandelbrot, julia or dimension");
    const char *what = argv[optind++];
    if (!strcmp(what, "dimension")) {
        if (optind + 1 != argc)
            return cli_usage_error(cmd, "dimension: expected exactly one input file");
        return run_dimension(&a, argv[optind]);
    }
    if (optind != argc)
        return cli_usage_error(cmd, "unexpected argument '%s'", argv[optind]);
    if (!a.output)
        return cli_usage_error(cmd, "%s: -o OUT is required", what);
    bool koch = !strcmp(what, "koch") || !strcmp(what, "snowflake");
    bool set = !strcmp(what, "mandelbrot") || !strcmp(what, "julia");
    if (koch && a.depth > GEO_KOCH_MAX_DEPTH)
        return cli_usage_error(cmd, "--depth: koch allows at most %d", GEO_KOCH_MAX_DEPTH);
    if (set && !has_ext(a.output, "png") && !has_ext(a.output, "ppm"))
        return cli_usage_error(cmd, "%s: %s images are written as .png or .ppm", a.output, what);
    /* The output's size follows from the options: a request past the
     * memory limit is a bad option value, refused before any work. */
    bool tree = !strcmp(what, "tree");
    geo_status s = GEO_OK;
    if (koch) {
        uint32_t depth = a.depth ? a.depth : 5;
        char n[32];
        s = geo_check_memory(geo_fractal_koch_bytes(depth, !strcmp(what, "snowflake")), a.memory_limit,
                             "%s: depth %u would make %s points", what, depth,
                             geo_count_text(((uint64_t)1 << (2 * depth)) * (strcmp(what, "snowflake") ? 1 : 3) + 1,
                                            n, sizeof n));
    } else if (tree) {
        geo_tree_options o;
        tree_options(&a, &o);
        s = geo_fractal_tree_check(&o);
    } else if (set) {
        geo_escape_options o;
        escape_options(&a, !strcmp(what, "julia"), &o);
        s = geo_fractal_escape_check(&o);
    }
    if (s)
        return cli_usage_error(cmd, "%s", geo_last_error());
    if (koch)
        return run_koch(&a, !strcmp(what, "snowflake"));
    if (!strcmp(what, "tree"))
        return run_tree(&a);
    if (set)
        return run_escape(&a, !strcmp(what, "julia"));
    return cli_usage_error(cmd, "unknown fractal '%s'", what);
}

static int demo(const char *dir, FILE *log)
{
    char tree[1024], koch[1024];
    cli_path(tree, sizeof tree, dir, "fractal_tree.obj");
    cli_path(koch, sizeof koch, dir, "koch_snowflake.svg");
    fractal_args a;
    memset(&a, 0, sizeof a);
    a.seed = 3;
    a.quiet = true;
    a.output = tree;
    int rc = run_tree(&a);
    if (rc)
        return rc;
    a.output = koch;
    a.depth = 5;
    rc = run_koch(&a, true);
    if (rc)
        return rc;
    fprintf(log, "  %s: statistically self-similar tree with leaves (6 levels, 3 branches, seed 3)\n", tree);
    fprintf(log, "  %s: Koch snowflake, depth 5 (dimension ln4/ln3 = 1.26)\n", koch);
    return CLI_EXIT_OK;
}

const geo_cli_command geo_cli_cmd_fractal = {"fractal", "Koch curves, fractal trees, Mandelbrot/Julia sets, box-counting dimension",
                                             run, demo};
