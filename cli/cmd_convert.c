/* geo convert IN OUT: re-encode a mesh in another format. */
#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/mesh_order.h"
#include "geo/scene.h"

static void usage(FILE *out)
{
    fprintf(out, "Usage: geo convert IN OUT [options]\n"
                 "       geo convert IN -o OUT [options]\n\n"
                 "Converts between OBJ (+MTL), OFF, PLY, STL, .drc, .gltf and .glb; formats from the\n"
                 "extensions. Texture maps are found against IN's directory and copied beside OUT\n"
                 "(OBJ/MTL, .gltf; never over a different file: the copy gets a numbered name) or\n"
                 "embedded in a .glb; a missing image is a warning (and left out of glTF). MTL's\n"
                 "Kd and d/Tr become glTF's baseColorFactor, map_Kd its baseColorTexture and\n"
                 "map_Bump/bump its normalTexture.\n\n"
                 "glTF to glTF (.gltf/.glb both sides) keeps the scene: nodes with their names,\n"
                 "transforms and hierarchy, every scene and the default one, instancing (meshes\n"
                 "shared by nodes), primitives with their materials, textures, samplers and the\n"
                 "image bytes as they are (embedded in a .glb, files beside a .gltf), and verbatim\n"
                 "the animations, skins (with JOINTS_n/WEIGHTS_n) and morph targets (with\n"
                 "--optimize-order, which reorders the vertices, only the animations that move\n"
                 "nodes: a warning names the rest). Cameras and TEXCOORD_1 and up are not kept.\n"
                 "glTF to another format flattens the default scene, world transforms applied.\n\n"
                 "  --ascii            PLY/STL: write text (default for STL and PLY: binary)\n"
                 "  --big-endian       binary PLY: big-endian\n"
                 "  --no-normals, --no-uvs, --no-colors, --no-materials  drop attributes\n"
                 "  --optimize-order   triangles in vertex cache order, then vertices in first-use\n"
                 "                     order (triangle meshes; groups keep their faces)\n"
                 CLI_HELP_GLTF CLI_HELP_OUTPUT CLI_HELP_FROM CLI_HELP_TO CLI_HELP_QUIET);
}

static geo_status optimize_primitive(geo_mesh *mesh, uint32_t index, void *user)
{
    (void)index, (void)user;
    return geo_mesh_optimize_order(mesh, NULL);
}

/* glTF to glTF: the scene as it is (each primitive reordered with --optimize-order). */
static int convert_scene(const char *input, const char *output, const cli_io *io, bool optimize_order,
                         const geo_write_options *w)
{
    geo_scene *scene;
    int rc = cli_read_scene("convert", input, io->from, io->quiet, 0, &scene);
    if (rc)
        return rc;
    /* reordered vertices no longer match skin weights and morph targets */
    geo_scene_extras *extras;
    cli_scene_extras("convert", input, !optimize_order, io->quiet, &extras);
    cli_scene_counts counts;
    if (optimize_order)
        rc = cli_scene_each_primitive("convert", scene, optimize_primitive, NULL, &counts);
    if (!rc)
        rc = cli_write_scene_from("convert", input, output, io, scene, extras, w);
    geo_scene_extras_destroy(extras);
    geo_scene_destroy(scene);
    return rc;
}

static int run(int argc, char **argv)
{
    enum { O_ASCII = 256, O_BIG, O_NN, O_NU, O_NC, O_NM, O_ORDER };
    static const struct option longopts[] = {
        CLI_LONGOPT_OUTPUT,                     CLI_LONGOPT_FROM,
        CLI_LONGOPT_TO,                         {"ascii", no_argument, 0, O_ASCII},
        {"big-endian", no_argument, 0, O_BIG},  {"no-normals", no_argument, 0, O_NN},
        {"no-uvs", no_argument, 0, O_NU},       {"no-colors", no_argument, 0, O_NC},
        {"no-materials", no_argument, 0, O_NM}, CLI_LONGOPT_QUIET,
        {"optimize-order", no_argument, 0, O_ORDER}, CLI_LONGOPT_GLTF,
        {"help", no_argument, 0, 'h'},          {0, 0, 0, 0}};
    cli_io io = {0};
    bool optimize_order = false;
    geo_write_options w = geo_write_options_default();
    w.binary = true;
    int c;
    while ((c = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case O_ASCII: w.binary = false; break;
        case O_BIG: w.big_endian = true; break;
        case O_NN: w.no_normals = true; break;
        case O_NU: w.no_uvs = true; break;
        case O_NC: w.no_colors = true; break;
        case O_NM: w.no_materials = true; break;
        case O_ORDER: optimize_order = true; break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("convert", "unknown option");
        }
    }
    const char *output = io.output;
    int rest = argc - optind;
    if (!output && rest == 2)
        output = argv[optind + 1];
    else if (!(output && rest == 1))
        return cli_usage_error("convert", "expected an input and an output file");
    int bad = cli_gltf_check("convert", &io, output);
    if (bad)
        return bad;
    geo_gltf_write_options go;
    cli_gltf_apply(&io, &go);
    if (cli_scene_route(argv[optind], io.from, output, io.to))
        return convert_scene(argv[optind], output, &io, optimize_order, &w);
    geo_mesh *mesh;
    int rc = cli_read_mesh("convert", argv[optind], io.from, io.quiet, &mesh, NULL);
    if (rc)
        return rc;
    if (optimize_order) {
        geo_status st = geo_mesh_optimize_order(mesh, NULL);
        if (st) {
            geo_mesh_destroy(mesh);
            return cli_fail("convert", st);
        }
    }
    /* texture maps are relative to the input: the output gets copies of the images they name */
    w.source_path = strcmp(argv[optind], "-") ? argv[optind] : NULL;
    rc = cli_write_mesh_gltf("convert", output, io.to, mesh, &w, &go);
    geo_mesh_destroy(mesh);
    return rc;
}

const geo_cli_command geo_cli_cmd_convert = {"convert", "convert a mesh between OBJ, OFF, PLY, STL, .drc and glTF", run, NULL};
