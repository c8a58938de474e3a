/* geo normals IN -o OUT: recompute vertex normals (§7.7), with creases. */
#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/scene.h"

static void usage(FILE *out)
{
    fprintf(out, "Usage: geo normals IN -o OUT [--weight area|angle|uniform] [--crease DEG]\n\n"
                 "Computes per-vertex normals from the faces around each vertex.\n\n"
                 "  --weight W         face weighting: area (default), angle, uniform\n"
                 "  --crease DEG       split vertices where faces meet at more than DEG degrees\n"
                 "                     (0 = smooth everywhere, the default)\n"
                 CLI_HELP_OUTPUT CLI_HELP_FROM CLI_HELP_TO CLI_HELP_GLTF CLI_HELP_JSON CLI_HELP_QUIET
                 "glTF to glTF keeps the scene (nodes, transforms, instancing, materials, textures,\n"
                 "samplers, names): each primitive's normals are computed in its own mesh, a mesh\n"
                 "shared by several nodes once. Skins, morph targets and the animations of morph\n"
                 "weights are dropped, named in a warning (geo convert keeps them); animations\n"
                 "that only move nodes are kept.\n");
}

static geo_status normals_primitive(geo_mesh *mesh, uint32_t index, void *user)
{
    (void)index;
    return geo_mesh_compute_normals(mesh, user);
}

static int normals_scene(const char *input, const cli_io *io, const geo_normal_options *opt)
{
    geo_scene *scene;
    int rc = cli_read_scene("normals", input, io->from, io->quiet, 0, &scene);
    if (rc)
        return rc;
    geo_scene_extras *extras; /* what refers to vertices dropped (named in a warning), node animations kept */
    cli_scene_extras("normals", input, false, io->quiet, &extras);
    cli_scene_counts n;
    rc = cli_scene_each_primitive("normals", scene, normals_primitive, (void *)opt, &n);
    if (!rc)
        rc = cli_write_scene_from("normals", input, io->output, io, scene, extras, NULL);
    if (!rc && io->json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_int(&j, "vertices_in", (long long)n.vertices_in);
        cli_json_int(&j, "vertices_out", (long long)n.vertices_out);
        cli_json_int(&j, "faces", (long long)n.triangles_out);
        cli_json_int(&j, "meshes", n.meshes);
        cli_json_int(&j, "primitives", n.processed);
        cli_json_int(&j, "nodes", scene->node_count);
        cli_json_end(&j);
    } else if (!rc && !io->quiet) {
        fprintf(stderr, "geo normals: %u primitive(s) of %u mesh(es), %llu vertices (%llu split on creases) -> %s\n",
                n.processed, n.meshes, (unsigned long long)n.vertices_out,
                (unsigned long long)(n.vertices_out - n.vertices_in), io->output);
    }
    geo_scene_extras_destroy(extras);
    geo_scene_destroy(scene);
    return rc;
}

static int run(int argc, char **argv)
{
    enum { O_WEIGHT = 256, O_CREASE };
    static const struct option longopts[] = {
        CLI_LONGOPT_OUTPUT, {"weight", required_argument, 0, O_WEIGHT},
        {"crease", required_argument, 0, O_CREASE}, CLI_LONGOPT_FROM,
        CLI_LONGOPT_TO, CLI_LONGOPT_JSON,
        CLI_LONGOPT_QUIET, CLI_LONGOPT_GLTF, {"help", no_argument, 0, 'h'}, {0, 0, 0, 0}};
    cli_io io = {0};
    geo_normal_options opt = geo_normal_options_default();
    int c;
    while ((c = getopt_long(argc, argv, "o:jqh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case O_WEIGHT:
            if (geo_normal_weight_from_name(optarg, &opt.weight))
                return cli_usage_error("normals", "--weight: %s", geo_last_error());
            break;
        case O_CREASE:
            if (!cli_parse_float("normals", "--crease", optarg, &opt.crease_angle_degrees))
                return CLI_EXIT_USAGE;
            if (opt.crease_angle_degrees < 0 || opt.crease_angle_degrees > 180)
                return cli_usage_error("normals", "--crease: expected 0 to 180 degrees, got '%s'", optarg);
            break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("normals", "unknown option");
        }
    }
    const char *output = io.output;
    bool quiet = io.quiet, json = io.json;
    if (optind + 1 != argc || !output)
        return cli_usage_error("normals", "expected one input file and -o OUTPUT");
    int bad = cli_gltf_check("normals", &io, output);
    if (bad)
        return bad;
    if (cli_scene_route(argv[optind], io.from, output, io.to))
        return normals_scene(argv[optind], &io, &opt);
    geo_mesh *mesh;
    int rc = cli_read_mesh("normals", argv[optind], io.from, quiet, &mesh, NULL);
    if (rc)
        return rc;
    uint32_t before = mesh->vertex_count;
    geo_status s = geo_mesh_compute_normals(mesh, &opt);
    if (s) {
        geo_mesh_destroy(mesh);
        return cli_fail("normals", s);
    }
    geo_write_options wo = geo_write_options_default(); /* maps relative to the input: copied beside */
    wo.source_path = strcmp(argv[optind], "-") ? argv[optind] : NULL;
    geo_gltf_write_options go;
    cli_gltf_apply(&io, &go);
    rc = cli_write_mesh_gltf("normals", output, io.to, mesh, &wo, &go);
    if (!rc && json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_int(&j, "vertices_in", before);
        cli_json_int(&j, "vertices_out", mesh->vertex_count);
        cli_json_int(&j, "faces", mesh->face_count);
        cli_json_end(&j);
    } else if (!rc && !quiet) {
        fprintf(stderr, "geo normals: %u vertices (%u split on creases), %u faces -> %s\n", mesh->vertex_count,
                mesh->vertex_count - before, mesh->face_count, output);
    }
    geo_mesh_destroy(mesh);
    return rc;
}

const geo_cli_command geo_cli_cmd_normals = {"normals", "compute vertex normals (area/angle weighted, creases)",
                                             run, NULL};
