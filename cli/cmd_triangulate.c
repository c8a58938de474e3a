/* geo triangulate IN -o OUT [--method ear|cdt|fan|vector] [--strict] [--json]:
 * triangulates every n-gon of a mesh, or a planar polygon with holes given
 * as JSON rings (the earcut fixture format), writing triangles. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "demo_inputs.h"
#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/polygon.h"

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo triangulate IN -o OUT [--method ear|cdt|fan|vector] [--strict] [--json]\n\n"
            "Triangulates every face of more than three corners (faces are projected on their\n"
            "dominant plane; faces without area are dropped and counted). A non-planar face has\n"
            "no single area: it is measured on its best plane (its vector area), where every\n"
            "method must keep it, and the area its triangles cover in space is reported apart\n"
            "(surface_area_after, nonplanar_area, nonplanar_surface_area), with a warning.\n"
            "IN may also be a\n"
            "planar polygon with holes as JSON (.json): an array of rings, each an array of\n"
            "[x, y] points, ring 0 the outline, the others holes, open or closed, any winding.\n"
            "Its rings are checked: a ring crossing itself or another, a hole outside the\n"
            "outline or inside another hole is a warning naming the ring, and the triangles\n"
            "still cover only the outline minus its holes (crossing rings: by CDT, or ear\n"
            "clipping without CGAL, trimmed to that domain). Rings that cross in more places\n"
            "than corners + 2^20 are refused (exit 1): CDT needs a point at each crossing.\n\n"
            "  -m, --method M     ear (default: ear clipping with hole bridging), cdt\n"
            "                     (constrained Delaunay, needs CGAL), fan (convex only),\n"
            "                     vector (the book's concave-corner splitting)\n"
            "      --strict       a polygon's ring problems are an error (exit 1), not warnings\n"
            CLI_HELP_OUTPUT CLI_HELP_FROM
            "                     (or json: a polygon with holes, as for a .json file)\n"
            CLI_HELP_TO CLI_HELP_JSON CLI_HELP_QUIET CLI_HELP_OLD_FORMAT_FROM);
}

static bool has_suffix(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    if (n < m)
        return false;
    for (size_t i = 0; i < m; i++) {
        char c = s[n - m + i];
        if (c >= 'A' && c <= 'Z')
            c = (char)(c - 'A' + 'a');
        if (c != suffix[i])
            return false;
    }
    return true;
}

static int read_file(const char *path, char **text, size_t *size)
{
    FILE *f = strcmp(path, "-") == 0 ? stdin : fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "geo triangulate: %s: %s\n", path, strerror(errno));
        return CLI_EXIT_IO;
    }
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    while (buf) {
        if (n == cap) {
            char *b = cap > ((size_t)1 << 31) ? NULL : realloc(buf, cap * 2);
            if (!b) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = b;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0)
            break;
    }
    bool error = ferror(f);
    if (f != stdin)
        fclose(f);
    if (!buf) {
        fprintf(stderr, "geo triangulate: %s: out of memory\n", path);
        return CLI_EXIT_IO;
    }
    if (error) {
        free(buf);
        fprintf(stderr, "geo triangulate: %s: read error\n", path);
        return CLI_EXIT_IO;
    }
    *text = buf;
    *size = n;
    return CLI_EXIT_OK;
}

static void print_stats(bool json, bool quiet, bool mesh, const char *input, geo_triangulate_method method,
                        const geo_triangulate_stats *st)
{
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "input", input);
        cli_json_string(&j, "method", geo_triangulate_method_name(method));
        cli_json_int(&j, "polygons", (long long)st->polygons);
        cli_json_int(&j, "triangles", (long long)st->triangles);
        cli_json_int(&j, "degenerate", (long long)st->degenerate);
        cli_json_int(&j, "nonplanar", (long long)st->nonplanar);
        cli_json_int(&j, "steiner_points", (long long)st->steiner_points);
        if (mesh)
            cli_json_int(&j, "fallbacks", (long long)st->fallbacks);
        if (st->budget_fallbacks || st->crossing_fallbacks) {
            if (st->budget_fallbacks)
                cli_json_int(&j, "budget_fallbacks", (long long)st->budget_fallbacks);
            if (st->crossing_fallbacks)
                cli_json_int(&j, "crossing_fallbacks", (long long)st->crossing_fallbacks);
            cli_json_string(&j, "fallback_method", geo_triangulate_method_name(st->fallback_method));
        }
        if (st->warning_count)
            cli_json_int(&j, "warnings", (long long)st->warning_count);
        cli_json_number(&j, "area_before", st->area_before);
        cli_json_number(&j, "area_after", st->area_after);
        cli_json_number(&j, "deviation", st->deviation);
        cli_json_number(&j, "seconds", st->seconds);
        if (mesh) {
            cli_json_number(&j, "surface_area_after", st->surface_area_after);
            cli_json_number(&j, "nonplanar_area", st->nonplanar_area);
            cli_json_number(&j, "nonplanar_surface_area", st->nonplanar_surface_area);
        }
        cli_json_end(&j);
    }
    if (!quiet) {
        uint32_t shown = st->warning_count < GEO_TRIANGULATE_MAX_WARNINGS ? st->warning_count
                                                                           : GEO_TRIANGULATE_MAX_WARNINGS;
        for (uint32_t i = 0; i < shown; i++)
            fprintf(stderr, "geo triangulate: warning: %s: %s\n", input, st->warnings[i]);
        if (st->warning_count > shown)
            fprintf(stderr, "geo triangulate: %s: %u more warnings\n", input, st->warning_count - shown);
        fprintf(stderr, "geo triangulate: %s: %llu triangles (%s), area %.9g -> %.9g (deviation %.3g)\n", input,
                (unsigned long long)st->triangles, geo_triangulate_method_name(method), st->area_before,
                st->area_after, st->deviation);
        if (st->degenerate)
            fprintf(stderr, "geo triangulate: warning: %llu degenerate polygons dropped\n",
                    (unsigned long long)st->degenerate);
        if (st->budget_fallbacks)
            fprintf(stderr, "geo triangulate: note: %llu polygons past the %s method's work budget, %s instead\n",
                    (unsigned long long)st->budget_fallbacks, geo_triangulate_method_name(method),
                    geo_triangulate_method_name(st->fallback_method));
        if (st->crossing_fallbacks)
            fprintf(stderr, "geo triangulate: note: crossing rings, %s trimmed to the outline minus the holes\n",
                    geo_triangulate_method_name(st->fallback_method));
        if (st->fallbacks)
            fprintf(stderr, "geo triangulate: warning: %llu faces cross themselves, ear-clipped instead\n",
                    (unsigned long long)st->fallbacks);
        if (st->nonplanar) {
            /* a bent face has no single area: say what this choice of diagonals made of it */
            double excess = st->nonplanar_area > 0
                                ? (st->nonplanar_surface_area - st->nonplanar_area) / st->nonplanar_area
                                : 0;
            fprintf(stderr,
                    "geo triangulate: warning: %llu non-planar faces, triangulated on their best planes "
                    "(area %.9g there); bent, their triangles cover %.9g in space (%+.3g%%, depends on "
                    "the diagonals the method chose)\n",
                    (unsigned long long)st->nonplanar, st->nonplanar_area, st->nonplanar_surface_area,
                    100 * excess);
        }
    }
}

/* Polygon with holes from JSON -> triangle mesh in the z = 0 plane. */
static int run_polygon(const char *input, geo_triangulate_method method, bool strict, geo_mesh **mesh_out,
                       geo_triangulate_stats *stats)
{
    char *text;
    size_t size;
    int rc = read_file(input, &text, &size);
    if (rc)
        return rc;
    double *xy;
    uint32_t *offsets, rings;
    geo_status s = geo_polygon2d_parse_json(text, size, input, &xy, &offsets, &rings);
    free(text);
    if (s)
        return cli_fail("triangulate", s);
    geo_polygon2d poly = {xy, offsets, rings};
    geo_triangulate_options o = {.method = method, .strict = strict};
    geo_triangulation t;
    s = geo_polygon2d_triangulate(&poly, &o, &t, stats);
    free(xy);
    free(offsets);
    if (s == GEO_ERR_INVALID_DATA) {
        /* the library's ring messages do not know the file */
        fprintf(stderr, "geo triangulate: %s: %s\n", input, geo_last_error());
        return cli_exit_code(s);
    }
    if (s)
        return cli_fail("triangulate", s);
    geo_mesh *mesh;
    s = geo_mesh_create(NULL, &mesh);
    if (!s)
        s = geo_mesh_reserve(mesh, t.point_count, t.triangle_count, 3 * t.triangle_count);
    uint32_t first = 0;
    if (!s && t.point_count)
        s = geo_mesh_add_vertices(mesh, t.point_count, &first);
    if (!s) {
        for (uint32_t i = 0; i < t.point_count; i++) {
            mesh->positions[3 * i] = (float)t.points[2 * i];
            mesh->positions[3 * i + 1] = (float)t.points[2 * i + 1];
            mesh->positions[3 * i + 2] = 0.0f;
        }
        s = geo_mesh_add_faces(mesh, t.triangles, t.triangle_count, 3);
    }
    geo_triangulation_free(&t);
    if (s) {
        geo_mesh_destroy(mesh);
        return cli_fail("triangulate", s);
    }
    *mesh_out = mesh;
    return CLI_EXIT_OK;
}

static int run(int argc, char **argv)
{
    static const struct option longopts[] = {{"method", required_argument, 0, 'm'},
                                             {"strict", no_argument, 0, 'S'},
                                             CLI_LONGOPT_OUTPUT,
                                             CLI_LONGOPT_FROM,
                                             CLI_LONGOPT_TO,
                                             CLI_LONGOPT_JSON,
                                             CLI_LONGOPT_QUIET,
                                             CLI_LONGOPT_OLD_FORMAT,
                                             {"help", no_argument, 0, 'h'},
                                             {0, 0, 0, 0}};
    cli_io io = {.old_format = CLI_OLD_FORMAT_FROM};
    geo_triangulate_method method = GEO_TRIANGULATE_EAR;
    bool strict = false;
    int c;
    while ((c = getopt_long(argc, argv, "o:m:f:jqh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case 'm':
            if (geo_triangulate_method_from_name(optarg, &method))
                return cli_usage_error("triangulate", "--method: %s", geo_last_error());
            break;
        case 'S': strict = true; break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("triangulate", "unknown option");
        }
    }
    const char *output = io.output, *format = io.from;
    bool json = io.json, quiet = io.quiet;
    if (optind + 1 != argc)
        return cli_usage_error("triangulate", "expected exactly one input file");
    if (!output)
        return cli_usage_error("triangulate", "missing -o OUTPUT");
    const char *input = argv[optind];
    geo_mesh *mesh = NULL;
    geo_triangulate_stats st;
    int rc;
    bool polygon = has_suffix(input, ".json") || (format && strcmp(format, "json") == 0);
    if (polygon) {
        rc = run_polygon(input, method, strict, &mesh, &st);
        if (rc)
            return rc;
    } else {
        rc = cli_read_mesh("triangulate", input, format, quiet || json, &mesh, NULL);
        if (rc)
            return rc;
        geo_triangulate_options o = {.method = method};
        geo_status s = geo_mesh_triangulate(mesh, &o, &st);
        if (s) {
            geo_mesh_destroy(mesh);
            return cli_fail("triangulate", s);
        }
    }
    rc = cli_write_mesh("triangulate", output, io.to, mesh, NULL);
    geo_mesh_destroy(mesh);
    if (rc)
        return rc;
    print_stats(json, quiet, !polygon, input, method, &st);
    return CLI_EXIT_OK;
}

/* `geo demo`: the project's gear outline with five holes (data/gear.json),
 * triangulated by ear clipping and (when CGAL is in) by constrained
 * Delaunay, for comparison. */
static int demo(const char *dir, FILE *log)
{
    static const cli_demo_want want = {.what = "the gear polygon", .asset = "gear.json"};
    cli_demo_input in;
    if (!cli_demo_input_load(&want, "triangulate-ear.obj, triangulate-cdt.obj", log, &in))
        return CLI_DEMO_MISSING_INPUT;
    double *xy;
    uint32_t *offsets, rings;
    geo_status ps = geo_polygon2d_parse_json(in.data, in.size, in.origin, &xy, &offsets, &rings);
    char origin[sizeof in.origin];
    memcpy(origin, in.origin, sizeof origin);
    cli_demo_input_free(&in);
    if (ps)
        return cli_fail("triangulate", ps);
    geo_polygon2d poly = {xy, offsets, rings};
    int rc = CLI_EXIT_OK;
    const geo_triangulate_method methods[] = {GEO_TRIANGULATE_EAR, GEO_TRIANGULATE_CDT};
    for (int k = 0; k < 2 && !rc; k++) {
        geo_triangulate_options o = {.method = methods[k]};
        geo_triangulation t;
        geo_triangulate_stats st;
        geo_status s = geo_polygon2d_triangulate(&poly, &o, &t, &st);
        if (s == GEO_ERR_UNSUPPORTED) {
            fprintf(log, "triangulate-cdt.obj: skipped (%s)\n", geo_last_error());
            continue;
        }
        if (s) {
            rc = cli_fail("triangulate", s);
            break;
        }
        geo_mesh *mesh;
        s = geo_mesh_create(NULL, &mesh);
        uint32_t first;
        if (!s)
            s = geo_mesh_add_vertices(mesh, t.point_count, &first);
        if (!s) {
            for (uint32_t i = 0; i < t.point_count; i++) {
                mesh->positions[3 * i] = (float)t.points[2 * i];
                mesh->positions[3 * i + 1] = (float)t.points[2 * i + 1];
                mesh->positions[3 * i + 2] = 0;
            }
            s = geo_mesh_add_faces(mesh, t.triangles, t.triangle_count, 3);
        }
        geo_triangulation_free(&t);
        if (s) {
            geo_mesh_destroy(mesh);
            rc = cli_fail("triangulate", s);
            break;
        }
        char name[64], path[4096];
        snprintf(name, sizeof name, "triangulate-%s.obj", geo_triangulate_method_name(methods[k]));
        rc = cli_write_mesh("triangulate", cli_path(path, sizeof path, dir, name), NULL, mesh, NULL);
        geo_mesh_destroy(mesh);
        if (!rc)
            fprintf(log, "%s: gear with five holes (%s), %llu triangles by %s, area %.6g (deviation %.2g)\n", name,
                    origin, (unsigned long long)st.triangles,
                    methods[k] == GEO_TRIANGULATE_EAR ? "ear clipping" : "constrained Delaunay", st.area_after,
                    st.deviation);
    }
    free(xy);
    free(offsets);
    return rc;
}

const geo_cli_command geo_cli_cmd_triangulate = {"triangulate", "triangulate polygons (ear clipping, CDT, fan, vector)",
                                                 run, demo};
