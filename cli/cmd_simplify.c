/* geo simplify IN -o OUT: edge-collapse LOD (§13.8). */
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "demo_inputs.h"
#include "geo/io.h"
#include "geo/lod.h"
#include "geo/lod_peer.h"
#include "geo/mesh.h"
#include "geo/scene.h"

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo simplify IN -o OUT (--ratio R | --triangles N | --error E) [options]\n\n"
            "Simplifies a mesh by collapsing edges cheapest first under the quadric error metric.\n\n"
            "  --ratio R          keep this fraction of the triangles (default 0.5)\n"
            "  --triangles N      keep this many triangles\n"
            "  --error E          stop before the error exceeds E x the bounding-box diagonal\n"
            "  --mode M           collapse (optimal placement, default) or halfedge (vertices keep\n"
            "                     their original data, the book's vertex removal)\n"
            "  --lock-border      boundary vertices never move\n"
            "  --attribute-weights uv=W,normal=W,color=W\n"
            "                      let these attributes' error enter the quadric with weight W,\n"
            "                      relative to each attribute's range: 1 counts a change over the\n"
            "                      whole atlas (or a normal turned around) like a distance of the\n"
            "                      bounding-box diagonal. 0, the default, leaves an attribute out:\n"
            "                      on the textured benchmark every uv weight tried cost Hausdorff\n"
            "                      distance for little less texture stretch\n"
            "  --levels R1,R2,...  write several levels from one pass; -o takes a %%d for the level\n"
            "                     number, e.g. -o out_%%d.obj\n"
            "  --progressive F    also write the progressive mesh (collapse records) to F\n"
            "  --backend B        geo (default), or a peer for cross-checking: openmesh (Decimater,\n"
            "                     ModQuadric + ModNormalFlipping) or cgal (edge_collapse with the\n"
            "                     Garland-Heckbert plane policies). Peers need an oriented manifold\n"
            "                     input, keep positions only, place vertices their own way (no\n"
            "                     --mode) and take neither --levels nor --progressive. Their error\n"
            "                     is the RMS distance to the planes of the worst collapse in their\n"
            "                     own quadrics (area-weighted for openmesh, unweighted for cgal)\n"
            CLI_HELP_OUTPUT CLI_HELP_FROM CLI_HELP_TO CLI_HELP_GLTF
            "  --json             statistics as JSON on stdout: triangles_in, triangles_out,\n"
            "                     error, seconds\n"
            CLI_HELP_QUIET
            "Texture, normal and colour seams (vertices split at one position) simplify along\n"
            "themselves: both sides collapse together, each keeping its own attributes, so the\n"
            "surface welded by position opens no crack; seam ends and junctions stay. Boundaries\n"
            "between materials over shared vertices move only along themselves too. No collapse\n"
            "may stretch a face's texture more than 16x (beyond an isometric map's stretch). Texture\n"
            "images are copied beside the output (or embedded in a .glb), as geo convert does. A mesh\n"
            "that cannot come down to the target (every collapse left would make it non-manifold or\n"
            "turn a face over) is written as far as it came, with a warning.\n"
            "glTF to glTF (without --levels or --progressive) keeps the scene: every primitive\n"
            "is simplified on its own with the same options (--triangles N becomes the ratio\n"
            "N / the scene's triangles), a mesh shared by several nodes once; nodes, transforms,\n"
            "instancing, materials, textures, samplers and names stay, and so do animations\n"
            "that only move nodes; skins, morph targets and the animations of morph weights\n"
            "are dropped, named in a warning (geo convert keeps them). Other outputs, and\n"
            "--levels or --progressive, take the default scene flattened.\n");
}

static bool parse_ratio(const char *text, double *out)
{
    char *end;
    double v = strtod(text, &end);
    if (end == text || *end || !(v > 0 && v <= 1))
        return false;
    *out = v;
    return true;
}

/* "uv=W,normal=W,color=W" (any subset, any order) into weights[uv, normal, colour]. */
static bool parse_attribute_weights(const char *text, float weights[3])
{
    static const char *const names[3] = {"uv", "normal", "color"};
    const char *p = text;
    while (*p) {
        int which = -1;
        for (int i = 0; i < 3; i++) {
            size_t len = strlen(names[i]);
            if (strncmp(p, names[i], len) == 0 && p[len] == '=') {
                which = i;
                p += len + 1;
                break;
            }
        }
        if (which < 0)
            return false;
        char *end;
        double w = strtod(p, &end);
        if (end == p || !(w >= 0 && w <= 1e6) || (*end && (*end != ',' || !end[1])))
            return false;
        weights[which] = (float)w;
        p = *end ? end + 1 : end;
    }
    return p != text;
}

static void print_stats(const geo_lod_stats *st, geo_lod_backend backend, const char *output, bool json, bool quiet)
{
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "output", output);
        cli_json_string(&j, "backend", geo_lod_backend_name(backend));
        cli_json_int(&j, "triangles_in", (long long)st->triangles_in);
        cli_json_int(&j, "triangles_out", (long long)st->triangles_out);
        cli_json_int(&j, "vertices_in", st->vertices_in);
        cli_json_int(&j, "vertices_out", st->vertices_out);
        cli_json_number(&j, "error", st->error);
        cli_json_number(&j, "error_relative", st->error_relative);
        cli_json_int(&j, "collapses", st->collapses);
        cli_json_int(&j, "rejected_flip", st->rejected_flip);
        cli_json_int(&j, "rejected_topology", st->rejected_topology);
        cli_json_int(&j, "locked_vertices", st->locked_vertices);
        cli_json_int(&j, "repaired_folds", st->repaired_folds);
        cli_json_number(&j, "seconds", st->seconds);
        cli_json_end(&j);
    } else if (!quiet) {
        fprintf(stderr, "geo simplify%s%s: %llu -> %llu triangles, error %.3g (%.3g of the diagonal), %.3f s -> %s\n",
                backend ? " --backend " : "", backend ? geo_lod_backend_name(backend) : "",
                (unsigned long long)st->triangles_in, (unsigned long long)st->triangles_out, st->error,
                st->error_relative, st->seconds, output);
    }
}

/* A run without an error limit that ends above its triangle target had
 * every collapse left refused: say so rather than pass the count off as
 * the target. */
static void warn_short_of_target(const geo_lod_stats *st, const geo_lod_options *o, bool quiet)
{
    uint64_t target = st->triangles_target;
    if (!quiet && o->max_error == 0 && target && target < st->triangles_in && st->triangles_out > target)
        fprintf(stderr,
                "geo simplify: warning: stopped at %llu triangles, above the target of %llu: every collapse left "
                "would make the surface non-manifold or turn a face over\n",
                (unsigned long long)st->triangles_out, (unsigned long long)target);
}

typedef struct simplify_scene_run {
    geo_lod_backend backend;
    const geo_lod_options *options;
    geo_lod_stats total;
    uint64_t nonmanifold_edges;
    bool validate;
} simplify_scene_run;

static geo_status simplify_primitive(geo_mesh *mesh, uint32_t index, void *user)
{
    simplify_scene_run *r = user;
    geo_mesh_report report;
    if (r->validate && geo_mesh_validate(mesh, &report) == GEO_OK && !report.manifold)
        r->nonmanifold_edges += report.nonmanifold_edges;
    geo_lod_stats st;
    geo_status s = geo_lod_peer_simplify(mesh, r->backend, r->options, &st);
    if (s)
        return s;
    geo_lod_stats *t = &r->total;
    if (index == 0) {
        *t = st;
        return GEO_OK;
    }
    t->triangles_in += st.triangles_in;
    t->triangles_out += st.triangles_out;
    t->triangles_target += st.triangles_target;
    t->vertices_in += st.vertices_in;
    t->vertices_out += st.vertices_out;
    t->collapses += st.collapses;
    t->rejected_flip += st.rejected_flip;
    t->rejected_topology += st.rejected_topology;
    t->repaired_folds += st.repaired_folds;
    t->locked_vertices += st.locked_vertices;
    t->error = st.error > t->error ? st.error : t->error;
    t->error_relative = st.error_relative > t->error_relative ? st.error_relative : t->error_relative;
    t->seconds += st.seconds;
    return GEO_OK;
}

/* glTF to glTF: each primitive simplified in its own mesh, the scene kept. */
static int simplify_scene(const char *input, const cli_io *io, geo_lod_backend backend, geo_lod_options o)
{
    geo_scene *scene;
    int rc = cli_read_scene("simplify", input, io->from, io->quiet, 0, &scene);
    if (rc)
        return rc;
    geo_scene_extras *extras; /* what refers to vertices dropped (named in a warning), node animations kept */
    cli_scene_extras("simplify", input, false, io->quiet, &extras);
    if (o.target_triangles) { /* a count for the whole scene: the same ratio for every primitive */
        uint64_t total = 0;
        for (uint32_t i = 0; i < scene->mesh_count; i++)
            for (uint32_t p = 0; p < scene->meshes[i].primitive_count; p++)
                total += geo_mesh_triangle_count(scene->meshes[i].primitives[p].mesh);
        if (!io->quiet && o.target_triangles >= total)
            fprintf(stderr, "geo simplify: warning: target %llu triangles is not below the input's %llu; nothing to do\n",
                    (unsigned long long)o.target_triangles, (unsigned long long)total);
        o.target_ratio = total && o.target_triangles < total ? (double)o.target_triangles / (double)total : 1.0;
        o.target_triangles = 0;
    }
    simplify_scene_run r;
    memset(&r, 0, sizeof r);
    r.backend = backend;
    r.options = &o;
    r.validate = !io->quiet && backend == GEO_LOD_BACKEND_GEO;
    cli_scene_counts n;
    rc = cli_scene_each_primitive("simplify", scene, simplify_primitive, &r, &n);
    if (!rc && r.nonmanifold_edges)
        fprintf(stderr, "geo simplify: warning: the input is not manifold (%llu non-manifold edges); those parts are "
                        "kept as they are\n",
                (unsigned long long)r.nonmanifold_edges);
    if (!rc)
        rc = cli_write_scene_from("simplify", input, io->output, io, scene, extras, NULL);
    if (!rc) {
        print_stats(&r.total, backend, io->output, io->json, io->quiet);
        warn_short_of_target(&r.total, &o, io->quiet);
        if (!io->quiet && !io->json)
            fprintf(stderr, "geo simplify: %u primitive(s) of %u mesh(es) simplified, %u node(s) kept\n", n.processed,
                    n.meshes, scene->node_count);
    }
    geo_scene_extras_destroy(extras);
    geo_scene_destroy(scene);
    return rc;
}

static int run(int argc, char **argv)
{
    enum { O_RATIO = 256, O_TRIS, O_ERROR, O_MODE, O_LOCK, O_LEVELS, O_PM, O_BACKEND, O_WEIGHTS };
    static const struct option longopts[] = {
        CLI_LONGOPT_OUTPUT,                          {"ratio", required_argument, 0, O_RATIO},
        {"triangles", required_argument, 0, O_TRIS}, {"error", required_argument, 0, O_ERROR},
        {"mode", required_argument, 0, O_MODE},      {"lock-border", no_argument, 0, O_LOCK},
        {"levels", required_argument, 0, O_LEVELS},  {"progressive", required_argument, 0, O_PM},
        CLI_LONGOPT_FROM,                            CLI_LONGOPT_TO,
        {"backend", required_argument, 0, O_BACKEND}, {"attribute-weights", required_argument, 0, O_WEIGHTS},
        CLI_LONGOPT_JSON,                            CLI_LONGOPT_QUIET,
        CLI_LONGOPT_GLTF,
        {"help", no_argument, 0, 'h'},               {0, 0, 0, 0}};
    geo_lod_options o = geo_lod_options_default();
    const char *levels_text = NULL, *pm_path = NULL;
    cli_io io = {0};
    geo_lod_backend backend = GEO_LOD_BACKEND_GEO;
    int c;
    while ((c = getopt_long(argc, argv, "o:jqh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case O_RATIO:
            if (!parse_ratio(optarg, &o.target_ratio))
                return cli_usage_error("simplify", "--ratio: expected a number in (0, 1], got '%s'", optarg);
            break;
        case O_TRIS: {
            uint32_t n;
            if (!cli_parse_uint("simplify", "--triangles", optarg, 1, UINT32_MAX, &n))
                return CLI_EXIT_USAGE;
            o.target_triangles = n;
            break;
        }
        case O_ERROR: {
            float e;
            if (!cli_parse_float("simplify", "--error", optarg, &e))
                return CLI_EXIT_USAGE;
            if (e <= 0)
                return cli_usage_error("simplify", "--error: must be positive, got '%s'", optarg);
            o.max_error = e;
            break;
        }
        case O_MODE:
            if (geo_lod_mode_from_name(optarg, &o.mode))
                return cli_usage_error("simplify", "--mode: %s", geo_last_error());
            break;
        case O_LOCK: o.lock_border = true; break;
        case O_WEIGHTS:
            if (!parse_attribute_weights(optarg, o.attribute_weights))
                return cli_usage_error("simplify", "--attribute-weights: expected uv=W,normal=W,color=W with W >= 0, got '%s'",
                                       optarg);
            break;
        case O_LEVELS: levels_text = optarg; break;
        case O_PM: pm_path = optarg; break;
        case O_BACKEND:
            if (geo_lod_backend_from_name(optarg, &backend))
                return cli_usage_error("simplify", "--backend: %s", geo_last_error());
            break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("simplify", "unknown option");
        }
    }
    const char *output = io.output, *to = io.to;
    bool json = io.json, quiet = io.quiet;
    if (optind + 1 != argc || !output)
        return cli_usage_error("simplify", "expected one input file and -o OUTPUT");
    int bad = cli_gltf_check("simplify", &io, output);
    if (bad)
        return bad;
    if (backend != GEO_LOD_BACKEND_GEO && (levels_text || pm_path))
        return cli_usage_error("simplify", "--levels and --progressive need --backend geo");
    if (!geo_lod_backend_available(backend)) {
        fprintf(stderr, "geo simplify: the %s backend is not built in (libgeo was built without %s)\n",
                geo_lod_backend_name(backend), backend == GEO_LOD_BACKEND_CGAL ? "CGAL" : "OpenMesh");
        return CLI_EXIT_UNSUPPORTED;
    }
    double levels[32];
    uint32_t level_count = 0;
    if (levels_text) {
        const char *p = levels_text;
        while (*p) {
            char *end;
            double v = strtod(p, &end);
            if (end == p || !(v > 0 && v <= 1) || level_count == 32 || (level_count && v > levels[level_count - 1]))
                return cli_usage_error("simplify", "--levels: expected decreasing ratios in (0, 1], got '%s'",
                                       levels_text);
            levels[level_count++] = v;
            p = *end == ',' ? end + 1 : end;
            if (*end && *end != ',')
                return cli_usage_error("simplify", "--levels: expected R1,R2,..., got '%s'", levels_text);
        }
        if (!strstr(output, "%d"))
            return cli_usage_error("simplify", "--levels: the output name needs a %%d for the level number");
    }

    if (!level_count && !pm_path && cli_scene_route(argv[optind], io.from, output, to))
        return simplify_scene(argv[optind], &io, backend, o);
    geo_mesh *mesh;
    int rc = cli_read_mesh("simplify", argv[optind], io.from, quiet, &mesh, NULL);
    if (rc)
        return rc;
    geo_mesh_report report;
    if (!quiet && backend == GEO_LOD_BACKEND_GEO && geo_mesh_validate(mesh, &report) == GEO_OK && !report.manifold)
        fprintf(stderr, "geo simplify: warning: the input is not manifold (%llu non-manifold edges, %u vertices); "
                        "those parts are kept as they are\n",
                (unsigned long long)report.nonmanifold_edges, report.nonmanifold_vertices);
    uint64_t in_tris = geo_mesh_triangle_count(mesh);
    if (!quiet && o.target_triangles >= in_tris && o.target_triangles)
        fprintf(stderr, "geo simplify: warning: target %llu triangles is not below the input's %llu; nothing to do\n",
                (unsigned long long)o.target_triangles, (unsigned long long)in_tris);
    /* texture maps are relative to the input: the outputs get copies of the images they name */
    geo_write_options wo = geo_write_options_default();
    wo.source_path = strcmp(argv[optind], "-") ? argv[optind] : NULL;
    geo_gltf_write_options go;
    cli_gltf_apply(&io, &go);
    geo_status s;
    /* The progressive mesh is built from the input, so keep it when the
     * simplification below works in place. */
    geo_mesh *original = NULL;
    s = pm_path && !level_count ? geo_mesh_copy(mesh, &original) : GEO_OK;
    if (!s && level_count) {
        geo_mesh *out[32];
        geo_lod_stats st[32];
        s = geo_lod_simplify_levels(mesh, &o, levels, level_count, out, st);
        for (uint32_t i = 0; i < level_count && !s; i++) {
            char path[4096];
            snprintf(path, sizeof path, output, (int)i);
            rc = rc ? rc : cli_write_mesh_gltf("simplify", path, to, out[i], &wo, &go);
            if (!rc) {
                print_stats(&st[i], backend, path, json, quiet);
                warn_short_of_target(&st[i], &o, quiet);
            }
        }
        for (uint32_t i = 0; i < level_count && !s; i++)
            geo_mesh_destroy(out[i]);
    } else if (!s) {
        geo_lod_stats st;
        s = geo_lod_peer_simplify(mesh, backend, &o, &st);
        if (!s) {
            rc = cli_write_mesh_gltf("simplify", output, to, mesh, &wo, &go);
            if (!rc) {
                print_stats(&st, backend, output, json, quiet);
                warn_short_of_target(&st, &o, quiet);
            }
        }
    }
    if (!s && !rc && pm_path) {
        geo_progressive_mesh *pm;
        s = geo_lod_progressive(original ? original : mesh, &o, &pm, NULL);
        if (!s) {
            s = geo_pm_write(pm, pm_path);
            geo_progressive_destroy(pm);
        }
    }
    geo_mesh_destroy(original);
    geo_mesh_destroy(mesh);
    if (s)
        return cli_fail("simplify", s);
    return rc;
}

/* `geo demo`: an LOD chain of the Stanford bunny, as CGAL's demo data
 * (libcgal-demo) ships it. */
static int demo(const char *dir, FILE *log)
{
    static const cli_demo_want want = {
        .what = "the Stanford bunny",
        .package = "libcgal-demo",
        .archive = "/usr/share/doc/libcgal-dev/data.tar.gz",
        .archive_env = "CGAL_DATA_TAR",
        .file = "data/meshes/bunny00.off",
        .shared = "models/stanford-bunny.obj",
    };
    cli_demo_input in;
    if (!cli_demo_input_load(&want, "lod_0.obj, lod_1.obj, lod_2.obj", log, &in))
        return CLI_DEMO_MISSING_INPUT;
    geo_mesh *mesh = NULL;
    geo_status rs = geo_mesh_read_memory(in.data, in.size, in.name, NULL, &mesh, NULL);
    if (rs) {
        cli_demo_input_free(&in);
        return cli_fail("simplify", rs);
    }
    char what[600];
    snprintf(what, sizeof what, "Stanford bunny (%s)", in.origin);
    cli_demo_input_free(&in);
    const double ratios[3] = {0.25, 0.05, 0.01};
    geo_mesh *out[3];
    geo_lod_stats st[3];
    geo_status s = geo_lod_simplify_levels(mesh, NULL, ratios, 3, out, st);
    geo_mesh_destroy(mesh);
    if (s)
        return cli_fail("simplify", s);
    int rc = CLI_EXIT_OK;
    for (int i = 0; i < 3; i++) {
        char name[64], path[4096];
        snprintf(name, sizeof name, "lod_%d.obj", i);
        if (!rc)
            rc = cli_write_mesh("simplify", cli_path(path, sizeof path, dir, name), NULL, out[i], NULL);
        if (!rc)
            fprintf(log, "%s: %s at %g%% of its %llu triangles by quadric edge collapse (error %.2g of the size)\n",
                    name, what, ratios[i] * 100, (unsigned long long)st[i].triangles_in, st[i].error_relative);
        geo_mesh_destroy(out[i]);
    }
    return rc;
}

const geo_cli_command geo_cli_cmd_simplify = {"simplify", "simplify a mesh by quadric edge collapse (LOD)", run,
                                              demo};
