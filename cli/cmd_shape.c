/* geo shape KIND -o OUT: tessellated quadrics and primitives (§8.5). */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/shapes.h"

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo shape sphere|icosphere|ellipsoid|torus|cone|cylinder|box|grid -o OUT [options]\n\n"
            "Writes a shape as a triangle mesh with normals and UVs, centred at the origin with\n"
            "Z as its axis. Closed shapes are watertight (one vertex per position); --seams\n"
            "duplicates vertices along UV seams and creases for texturing and sharp edges.\n\n"
            "  --segments N       divisions around the axis (default 32; torus 48), per box edge\n"
            "                     (default 1) or along the grid's X (default 10)\n"
            "  --rings N          sphere/ellipsoid stacks (default segments/2), torus tube segments\n"
            "                     (default segments/2), cone/cylinder stacks (default 1), grid Y cells\n"
            "  --level L          icosphere subdivisions (default 3, 0 = icosahedron)\n"
            "  --radius R         sphere, icosphere, cone, cylinder (default 1)\n"
            "  --radii A,B,C      ellipsoid semi-axes (default 1,0.75,0.5)\n"
            "  --major R          torus radius to the tube's centre (default 1)\n"
            "  --minor r          torus tube radius, less than --major (default 0.25)\n"
            "  --height H         cone, cylinder (default 2)\n"
            "  --size X,Y,Z       box extents (default 1,1,1); grid takes X,Y (default 1,1)\n"
            "  --seams            split vertices at UV seams and creases (GPU layout)\n"
            "  --no-caps          cone, cylinder: leave the ends open\n"
            CLI_HELP_OUTPUT CLI_HELP_TO
            "  --json             statistics as JSON on stdout: vertices, faces, area, volume\n"
            CLI_HELP_QUIET CLI_HELP_OLD_FORMAT_TO);
}

/* Which options each shape reads, so a misplaced one is reported, not ignored. */
enum {
    USE_SEGMENTS = 1 << 0,
    USE_RINGS = 1 << 1,
    USE_LEVEL = 1 << 2,
    USE_RADIUS = 1 << 3,
    USE_RADII = 1 << 4,
    USE_TORUS = 1 << 5,
    USE_HEIGHT = 1 << 6,
    USE_SIZE = 1 << 7,
    USE_CAPS = 1 << 8
};

static unsigned options_of(geo_shape_kind kind)
{
    switch (kind) {
    case GEO_SHAPE_SPHERE: return USE_SEGMENTS | USE_RINGS | USE_RADIUS;
    case GEO_SHAPE_ICOSPHERE: return USE_LEVEL | USE_RADIUS;
    case GEO_SHAPE_ELLIPSOID: return USE_SEGMENTS | USE_RINGS | USE_RADII;
    case GEO_SHAPE_TORUS: return USE_SEGMENTS | USE_RINGS | USE_TORUS;
    case GEO_SHAPE_CONE:
    case GEO_SHAPE_CYLINDER: return USE_SEGMENTS | USE_RINGS | USE_RADIUS | USE_HEIGHT | USE_CAPS;
    case GEO_SHAPE_BOX: return USE_SEGMENTS | USE_SIZE;
    case GEO_SHAPE_GRID: return USE_SEGMENTS | USE_RINGS | USE_SIZE;
    }
    return 0;
}

static bool positive(const char *option, float value)
{
    if (value > 0)
        return true;
    cli_usage_error("shape", "%s: expected a positive number, got %g", option, (double)value);
    return false;
}

/* "X,Y,Z", or "X,Y" when two components are enough (the grid). */
static bool parse_size(const char *text, bool allow_two, float out[3])
{
    const char *comma = strchr(text, ',');
    if (allow_two && comma && !strchr(comma + 1, ',')) {
        char buf[128];
        snprintf(buf, sizeof buf, "%s,1", text);
        if (strlen(text) + 3 > sizeof buf || !cli_parse_vec3("shape", "--size", buf, out))
            return false;
        out[2] = 0;
    } else if (!cli_parse_vec3("shape", "--size", text, out)) {
        return false;
    }
    for (int k = 0; k < (allow_two ? 2 : 3); k++)
        if (!positive("--size", out[k]))
            return false;
    return true;
}

static int run(int argc, char **argv)
{
    enum { O_SEGMENTS = 256, O_RINGS, O_LEVEL, O_RADIUS, O_RADII, O_MAJOR, O_MINOR, O_HEIGHT, O_SIZE,
           O_SEAMS, O_NO_CAPS };
    static const struct option longopts[] = {
        {"segments", required_argument, 0, O_SEGMENTS}, {"rings", required_argument, 0, O_RINGS},
        {"level", required_argument, 0, O_LEVEL},       {"radius", required_argument, 0, O_RADIUS},
        {"radii", required_argument, 0, O_RADII},       {"major", required_argument, 0, O_MAJOR},
        {"minor", required_argument, 0, O_MINOR},       {"height", required_argument, 0, O_HEIGHT},
        {"size", required_argument, 0, O_SIZE},         {"seams", no_argument, 0, O_SEAMS},
        {"no-caps", no_argument, 0, O_NO_CAPS},         CLI_LONGOPT_OUTPUT,
        CLI_LONGOPT_TO,                                 CLI_LONGOPT_JSON,
        CLI_LONGOPT_QUIET,                              CLI_LONGOPT_OLD_FORMAT,
        {"help", no_argument, 0, 'h'},                  {0, 0, 0, 0}};
    geo_shape_options o = geo_shape_options_default();
    const char *size_text = NULL;
    cli_io io = {.old_format = CLI_OLD_FORMAT_TO};
    unsigned given = 0;
    int c;
    while ((c = getopt_long(argc, argv, "o:jqh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case O_SEGMENTS:
            if (!cli_parse_uint("shape", "--segments", optarg, 1, GEO_SHAPE_MAX_SEGMENTS, &o.segments))
                return CLI_EXIT_USAGE;
            given |= USE_SEGMENTS;
            break;
        case O_RINGS:
            if (!cli_parse_uint("shape", "--rings", optarg, 1, GEO_SHAPE_MAX_SEGMENTS, &o.rings))
                return CLI_EXIT_USAGE;
            given |= USE_RINGS;
            break;
        case O_LEVEL:
            if (!cli_parse_uint("shape", "--level", optarg, 0, GEO_SHAPE_MAX_LEVEL, &o.level))
                return CLI_EXIT_USAGE;
            if (o.level == 0)
                o.level = GEO_SHAPE_LEVEL_ZERO;
            given |= USE_LEVEL;
            break;
        case O_RADIUS:
            if (!cli_parse_float("shape", "--radius", optarg, &o.radius) || !positive("--radius", o.radius))
                return CLI_EXIT_USAGE;
            given |= USE_RADIUS;
            break;
        case O_RADII:
            if (!cli_parse_vec3("shape", "--radii", optarg, o.radii) || !positive("--radii", o.radii[0]) ||
                !positive("--radii", o.radii[1]) || !positive("--radii", o.radii[2]))
                return CLI_EXIT_USAGE;
            given |= USE_RADII;
            break;
        case O_MAJOR:
            if (!cli_parse_float("shape", "--major", optarg, &o.major_radius) ||
                !positive("--major", o.major_radius))
                return CLI_EXIT_USAGE;
            given |= USE_TORUS;
            break;
        case O_MINOR:
            if (!cli_parse_float("shape", "--minor", optarg, &o.minor_radius) ||
                !positive("--minor", o.minor_radius))
                return CLI_EXIT_USAGE;
            given |= USE_TORUS;
            break;
        case O_HEIGHT:
            if (!cli_parse_float("shape", "--height", optarg, &o.height) || !positive("--height", o.height))
                return CLI_EXIT_USAGE;
            given |= USE_HEIGHT;
            break;
        case O_SIZE:
            size_text = optarg; /* parsed once the shape is known (grid takes X,Y) */
            given |= USE_SIZE;
            break;
        case O_SEAMS: o.seams = true; break;
        case O_NO_CAPS:
            o.no_caps = true;
            given |= USE_CAPS;
            break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("shape", "unknown option");
        }
    }
    const char *output = io.output;
    bool json = io.json, quiet = io.quiet;
    if (optind + 1 != argc)
        return cli_usage_error("shape", "expected one shape: sphere, icosphere, ellipsoid, torus, cone, "
                                        "cylinder, box or grid");
    geo_shape_kind kind;
    if (geo_shape_kind_from_name(argv[optind], &kind))
        return cli_usage_error("shape", "%s", geo_last_error());
    if (!output)
        return cli_usage_error("shape", "missing -o OUTPUT");
    if (json && strcmp(output, "-") == 0)
        return cli_usage_error("shape", "--json needs -o FILE: stdout carries the mesh");
    static const char *const option_names[] = {"--segments", "--rings", "--level", "--radius", "--radii",
                                               "--major/--minor", "--height", "--size", "--no-caps"};
    unsigned misplaced = given & ~options_of(kind);
    for (unsigned bit = 0; bit < sizeof option_names / sizeof option_names[0]; bit++)
        if (misplaced & (1u << bit))
            return cli_usage_error("shape", "%s does not apply to a %s", option_names[bit],
                                   geo_shape_kind_name(kind));
    if (size_text && !parse_size(size_text, kind == GEO_SHAPE_GRID, o.size))
        return CLI_EXIT_USAGE;

    geo_mesh *mesh;
    geo_status s = geo_shape_create(kind, &o, &mesh);
    /* A shape reads no data: a vertex count over the limit comes from the
     * option values alone, so it is a usage error like any out-of-range
     * value (README, exit codes), found before anything is allocated. */
    if (s == GEO_ERR_LIMIT)
        return cli_usage_error("shape", "%s", geo_last_error());
    if (s)
        return cli_fail("shape", s);
    int rc = cli_write_mesh("shape", output, io.to, mesh, NULL);
    if (!rc) {
        bool closed = geo_shape_is_closed(kind, &o);
        double area = geo_mesh_area(mesh), volume = closed ? geo_mesh_volume(mesh) : 0.0;
        if (json) {
            cli_json j;
            cli_json_begin(&j, stdout);
            cli_json_string(&j, "shape", geo_shape_kind_name(kind));
            cli_json_string(&j, "output", output);
            cli_json_int(&j, "vertices", mesh->vertex_count);
            cli_json_int(&j, "faces", mesh->face_count);
            cli_json_number(&j, "area", area);
            if (closed)
                cli_json_number(&j, "volume", volume);
            else
                cli_json_null(&j, "volume");
            cli_json_bool(&j, "closed", closed);
            cli_json_bool(&j, "seams", o.seams);
            cli_json_end(&j);
        }
        if (!quiet) {
            fprintf(stderr, "geo shape: %s -> %s: %u vertices, %u triangles, area %.6g", geo_shape_kind_name(kind),
                    output, mesh->vertex_count, mesh->face_count, area);
            if (closed)
                fprintf(stderr, ", volume %.6g", volume);
            fputc('\n', stderr);
        }
    }
    geo_mesh_destroy(mesh);
    return rc;
}

/* `geo demo`: one of each quadric of §8.5 plus the primitives, in OBJ with normals and UVs. */
static int demo(const char *dir, FILE *log)
{
    static const struct {
        const char *file;
        geo_shape_kind kind;
        const char *what;
    } items[] = {
        {"shape_sphere.obj", GEO_SHAPE_SPHERE, "UV sphere, 32 slices x 16 stacks, watertight"},
        {"shape_icosphere.obj", GEO_SHAPE_ICOSPHERE, "icosphere, 3 midpoint subdivisions, watertight"},
        {"shape_ellipsoid.obj", GEO_SHAPE_ELLIPSOID, "ellipsoid, semi-axes 1, 0.75, 0.5"},
        {"shape_torus.obj", GEO_SHAPE_TORUS, "torus, R = 1, r = 0.25, genus 1"},
        {"shape_cone.obj", GEO_SHAPE_CONE, "capped cone, 32 segments"},
        {"shape_cylinder.obj", GEO_SHAPE_CYLINDER, "capped cylinder, 32 segments"},
        {"shape_box_seams.obj", GEO_SHAPE_BOX, "unit cube with split vertices: flat normals, per-face UVs"},
        {"shape_grid.obj", GEO_SHAPE_GRID, "10 x 10 plane grid"},
    };
    for (size_t i = 0; i < sizeof items / sizeof items[0]; i++) {
        geo_shape_options o = geo_shape_options_default();
        o.seams = items[i].kind == GEO_SHAPE_BOX;
        geo_mesh *mesh;
        geo_status s = geo_shape_create(items[i].kind, &o, &mesh);
        if (s)
            return cli_fail("shape", s);
        char path[4096];
        int rc = cli_write_mesh("shape", cli_path(path, sizeof path, dir, items[i].file), NULL, mesh, NULL);
        if (!rc)
            fprintf(log, "%s: %s (%u vertices, %u triangles)\n", path, items[i].what, mesh->vertex_count,
                    mesh->face_count);
        geo_mesh_destroy(mesh);
        if (rc)
            return rc;
    }
    return CLI_EXIT_OK;
}

const geo_cli_command geo_cli_cmd_shape = {"shape", "write a sphere, icosphere, ellipsoid, torus, cone, cylinder, "
                                                    "box or grid mesh",
                                           run, demo};
