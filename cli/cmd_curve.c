/* geo curve: a spline through/near a list of points, as an OBJ polyline or SVG (book §8.7–8.15). */
#include <getopt.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "cli.h"
#include "demo_inputs.h"
#include "geo/curve.h"
#include "geo/io.h"
#include "geo/mesh.h"

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo curve --type TYPE --points FILE [options] -o OUT\n\n"
            "Builds a spline from a plain text point list (one \"x y [z]\" per line) and writes\n"
            "it as a polyline: OBJ (`l` element) or SVG (x/y projection), by OUT's extension\n"
            "(--to writes the polyline in that mesh format instead).\n\n"
            "  --type TYPE        bezier | catmull-rom | cardinal | bspline | natural | hermite\n"
            "                     (hermite: lines alternate position, tangent)\n"
            "  --points FILE      input points ('-' for stdin)\n"
            "  --degree D         bezier: segment degree (default 3; the file holds D*k + 1 points)\n"
            "  --tension T        cardinal: 0 = Catmull-Rom, 1 = zero tangents (default 0)\n"
            "  --param P          catmull-rom/cardinal/natural knots: uniform | centripetal | chordal\n"
            "  --closed           closed loop (catmull-rom, cardinal, bspline)\n"
            "  --segments N       N uniform steps per segment, by forward differencing\n"
            "  --tolerance T      adaptive halving until flat within T (default: 1e-3 of the extent)\n"
            "  -o, --output OUT   output file (.obj, .svg, ...)\n"
            CLI_HELP_TO CLI_HELP_JSON CLI_HELP_QUIET);
}

static bool is_svg(const char *path)
{
    size_t n = strlen(path);
    return n >= 4 && strcasecmp(path + n - 4, ".svg") == 0;
}

/* Builds the polyline mesh; returns an exit code. */
static int build(const char *command, const float *pts, uint32_t count, const geo_curve_options *o,
                 uint32_t segments, double tolerance, bool add_points, geo_mesh **out, geo_curve_stats *st,
                 uint32_t *segment_count)
{
    geo_curve *curve;
    geo_stream stream = {pts, 12};
    geo_status s = geo_curve_create(stream, count, o, NULL, &curve);
    if (s)
        return cli_fail(command, s);
    *segment_count = curve->segment_count;
    geo_mesh *m;
    s = geo_mesh_create(NULL, &m);
    if (!s) {
        geo_flatten_options fo = geo_flatten_options_default();
        fo.tolerance = tolerance;
        s = geo_curve_to_polyline(curve, segments, &fo, m, st);
    }
    for (uint32_t i = 0; add_points && !s && i < count; i++) {
        uint32_t v;
        s = geo_mesh_add_vertex(m, pts[i * 3], pts[i * 3 + 1], pts[i * 3 + 2], &v);
        if (!s)
            s = geo_mesh_add_point(m, v);
    }
    geo_curve_destroy(curve);
    if (s) {
        geo_mesh_destroy(m);
        return cli_fail(command, s);
    }
    *out = m;
    return CLI_EXIT_OK;
}

/* SVG by the extension unless a mesh format (--to) is asked for. */
static int write_output_as(const char *command, const char *path, const char *to, const geo_mesh *m)
{
    if (!to && is_svg(path)) {
        geo_status s = geo_polyline_write_svg(path, m, 512);
        return s ? cli_fail(command, s) : CLI_EXIT_OK;
    }
    return cli_write_mesh(command, path, to, m, NULL);
}

static int write_output(const char *command, const char *path, const geo_mesh *m)
{
    return write_output_as(command, path, NULL, m);
}

static int run(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"type", required_argument, 0, 't'},     {"points", required_argument, 0, 'p'},
        {"degree", required_argument, 0, 'd'},   {"tension", required_argument, 0, 'T'},
        {"param", required_argument, 0, 'P'},    {"closed", no_argument, 0, 'c'},
        {"segments", required_argument, 0, 'n'}, {"tolerance", required_argument, 0, 'e'},
        CLI_LONGOPT_OUTPUT,                      CLI_LONGOPT_TO,
        CLI_LONGOPT_JSON,                        CLI_LONGOPT_QUIET,
        {"help", no_argument, 0, 'h'},           {0, 0, 0, 0}};
    geo_curve_options o = geo_curve_options_default();
    const char *points_path = NULL;
    cli_io io = {0};
    bool have_type = false, have_segments = false, have_tol = false;
    uint32_t segments = 0;
    float tolerance = 0;
    int c;
    while ((c = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case 't':
            if (geo_curve_type_from_name(optarg, &o.type))
                return cli_usage_error("curve", "--type: %s", geo_last_error());
            have_type = true;
            break;
        case 'p': points_path = optarg; break;
        case 'd':
            if (!cli_parse_uint("curve", "--degree", optarg, 1, GEO_BEZIER_MAX_DEGREE, &o.degree))
                return CLI_EXIT_USAGE;
            break;
        case 'T':
            if (!cli_parse_float("curve", "--tension", optarg, &o.tension))
                return CLI_EXIT_USAGE;
            break;
        case 'P':
            if (geo_curve_parameterization_from_name(optarg, &o.parameterization))
                return cli_usage_error("curve", "--param: %s", geo_last_error());
            break;
        case 'c': o.closed = true; break;
        case 'n':
            if (!cli_parse_uint("curve", "--segments", optarg, 1, 1u << 24, &segments))
                return CLI_EXIT_USAGE;
            have_segments = true;
            break;
        case 'e':
            if (!cli_parse_float("curve", "--tolerance", optarg, &tolerance))
                return CLI_EXIT_USAGE;
            if (!(tolerance > 0))
                return cli_usage_error("curve", "--tolerance must be positive");
            have_tol = true;
            break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("curve", "unknown option");
        }
    }
    const char *out_path = io.output;
    bool json = io.json, quiet = io.quiet;
    if (optind != argc)
        return cli_usage_error("curve", "unexpected argument '%s'", argv[optind]);
    if (!have_type)
        return cli_usage_error("curve", "--type is required");
    if (!points_path)
        return cli_usage_error("curve", "--points is required");
    if (!out_path)
        return cli_usage_error("curve", "-o is required");
    if (have_segments && have_tol)
        return cli_usage_error("curve", "--segments and --tolerance exclude each other");
    if (o.type != GEO_CURVE_BEZIER && o.degree != 3)
        return cli_usage_error("curve", "--degree applies to --type bezier only");

    float *pts;
    uint32_t count;
    geo_status s = geo_points_read(points_path, NULL, &pts, &count);
    if (s)
        return cli_fail("curve", s);
    geo_mesh *m = NULL;
    geo_curve_stats st;
    uint32_t segs = 0;
    bool svg = !io.to && is_svg(out_path);
    int rc = build("curve", pts, count, &o, segments, tolerance, svg, &m, &st, &segs);
    geo_points_free(NULL, pts, count);
    if (rc)
        return rc;
    rc = write_output_as("curve", out_path, io.to, m);
    geo_mesh_destroy(m);
    if (rc)
        return rc;
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_int(&j, "input_points", count);
        cli_json_int(&j, "segments", segs);
        cli_json_int(&j, "points", st.points);
        cli_json_string(&j, "method", have_segments ? "forward-difference" : "adaptive");
        if (!have_segments) {
            cli_json_int(&j, "max_depth", st.max_depth_reached);
            cli_json_number(&j, "max_chord_error", st.max_chord_error);
        }
        cli_json_end(&j);
    }
    if (!quiet)
        fprintf(stderr, "geo curve: %u points -> %u segments -> %u polyline points (%s) -> %s\n", count, segs,
                st.points, have_segments ? "uniform" : "adaptive", out_path);
    return CLI_EXIT_OK;
}

/* `geo demo`: the project's heart outline (data/heart.txt) as closed
 * Catmull-Rom (uniform and centripetal), cardinal and B-spline loops. */
static int demo(const char *dir, FILE *log)
{
    static const cli_demo_want want = {.what = "the heart point set", .asset = "heart.txt"};
    static const struct { const char *file; geo_curve_type type; geo_curve_parameterization param; float tension; const char *what; } items[] = {
        {"curve_catmull_rom.svg", GEO_CURVE_CATMULL_ROM, GEO_PARAM_UNIFORM, 0, "closed uniform Catmull-Rom through"},
        {"curve_centripetal.svg", GEO_CURVE_CATMULL_ROM, GEO_PARAM_CENTRIPETAL, 0,
         "closed centripetal Catmull-Rom (no loop at the close pairs) through"},
        {"curve_cardinal.svg", GEO_CURVE_CARDINAL, GEO_PARAM_UNIFORM, 0.5f, "closed cardinal spline (tension 0.5) through"},
        {"curve_bspline.svg", GEO_CURVE_BSPLINE, GEO_PARAM_UNIFORM, 0, "closed uniform cubic B-spline approximating"}};
    cli_demo_input in;
    if (!cli_demo_input_load(&want, "curve_*.svg", log, &in))
        return CLI_DEMO_MISSING_INPUT;
    float *pts;
    uint32_t count;
    geo_status s = geo_points_read_memory(in.data, in.size, in.origin, NULL, &pts, &count);
    if (s) {
        cli_demo_input_free(&in);
        return cli_fail("curve", s);
    }
    char path[4096];
    int rc = CLI_EXIT_OK;
    for (size_t i = 0; i < sizeof items / sizeof items[0] && !rc; i++) {
        geo_curve_options o = geo_curve_options_default();
        o.type = items[i].type;
        o.parameterization = items[i].param;
        o.tension = items[i].tension;
        o.closed = true;
        geo_mesh *m = NULL;
        geo_curve_stats st;
        uint32_t segs = 0;
        rc = build("curve", pts, count, &o, 0, 0.002, true, &m, &st, &segs);
        if (rc)
            break;
        rc = write_output("curve", cli_path(path, sizeof path, dir, items[i].file), m);
        geo_mesh_destroy(m);
        if (!rc)
            fprintf(log, "%s: %s the %u points of %s, %u adaptive points\n", items[i].file, items[i].what,
                    count, in.origin, st.points);
    }
    geo_points_free(NULL, pts, count);
    cli_demo_input_free(&in);
    return rc;
}

const geo_cli_command geo_cli_cmd_curve = {"curve", "spline through points (Bézier, Catmull-Rom, B-spline, ...) to OBJ/SVG",
                                           run, demo};
