/* geo compress IN -o OUT.drc: Draco compression with draco_encoder's knobs;
 * -o OUT.glb / OUT.gltf: the same inside glTF (KHR_draco_mesh_compression),
 * or with --meshopt EXT_meshopt_compression, the scene kept when IN is glTF. */
#include <getopt.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "cli.h"
#include "geo/draco.h"
#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/scene.h"

static void usage(FILE *out)
{
    fprintf(out, "Usage: geo compress IN -o OUT.drc|OUT.glb|OUT.gltf [options]\n\n"
                 "Compresses a mesh with Draco (Edgebreaker connectivity, quantised attributes).\n"
                 "Positions are kept within (bounding box extent) / 2^qp per coordinate.\n"
                 "Read .drc back with any command, e.g. geo convert OUT.drc OUT.obj.\n"
                 "A .glb or .gltf output holds the Draco streams as KHR_draco_mesh_compression\n"
                 "(materials and textures kept; a glTF input keeps its scene), or with --meshopt\n"
                 "EXT_meshopt_compression + KHR_mesh_quantization, as gltfpack -c writes.\n\n"
                 "  --qp BITS          position quantisation, 1..30 (default 11)\n"
                 "  --qt BITS          texture coordinate quantisation, 1..30 (default 10)\n"
                 "  --qn BITS          normal quantisation, 1..30 (default 8)\n"
                 "  --cl LEVEL         compression level 0..10, higher is smaller and slower\n"
                 "                     (default 7)\n"
                 "  --no-normals, --no-uvs  drop attributes\n"
                 "  --meshopt          glTF output: meshopt instead of Draco (--qp/--qt/--qn: 1..16)\n"
                 "  -o, --output OUT   output (.drc, .glb or .gltf; '-' for stdout: .drc)\n"
                 CLI_HELP_FROM CLI_HELP_JSON CLI_HELP_QUIET);
}

/* The glTF output: Draco (default) or meshopt with the --qp/--qt/--qn bits. */
static int compress_gltf(const char *input, const char *output, cli_io *io, const geo_draco_options *d, bool level)
{
    if (level)
        return cli_usage_error("compress", "--cl applies to .drc output only");
    io->gltf.draco = !io->gltf.meshopt;
    int rc = cli_gltf_check("compress", io, output);
    if (rc)
        return rc;
    int hi = io->gltf.draco ? 30 : 16;
    if (d->position_bits > hi || d->uv_bits > hi || d->normal_bits > hi || d->normal_bits == 1)
        return cli_usage_error("compress", "--meshopt takes --qp/--qt 1..16 and --qn 2..16");
    geo_write_options w = geo_write_options_default();
    geo_gltf_write_options go;
    cli_gltf_apply(io, &go);
    go.position_bits = d->position_bits;
    go.normal_bits = d->normal_bits;
    go.uv_bits = d->uv_bits;
    w.no_normals = d->no_normals;
    w.no_uvs = d->no_uvs;
    w.source_path = strcmp(input, "-") ? input : NULL;
    bool quiet = io->quiet || io->json;
    if (cli_scene_route(input, io->from, output, NULL)) {
        geo_scene *scene;
        rc = cli_read_scene("compress", input, io->from, quiet, 0, &scene);
        if (rc)
            return rc;
        geo_scene_extras *extras;
        cli_scene_extras("compress", input, true, quiet, &extras);
        rc = cli_write_scene_gltf("compress", output, NULL, scene, extras, &w, &go);
        geo_scene_extras_destroy(extras);
        geo_scene_destroy(scene);
    } else {
        geo_mesh *mesh;
        rc = cli_read_mesh("compress", input, io->from, quiet, &mesh, NULL);
        if (rc)
            return rc;
        rc = cli_write_mesh_gltf("compress", output, NULL, mesh, &w, &go);
        geo_mesh_destroy(mesh);
    }
    if (rc)
        return rc;
    struct stat in_st, out_st;
    long long in_bytes = strcmp(input, "-") && stat(input, &in_st) == 0 ? (long long)in_st.st_size : -1;
    long long bytes = stat(output, &out_st) == 0 ? (long long)out_st.st_size : -1;
    const char *codec = io->gltf.draco ? "KHR_draco_mesh_compression" : "EXT_meshopt_compression";
    if (io->json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "input", input);
        cli_json_string(&j, "output", output);
        cli_json_string(&j, "codec", codec);
        cli_json_int(&j, "input_bytes", in_bytes);
        cli_json_int(&j, "bytes", bytes);
        cli_json_end(&j);
    }
    if (!io->quiet && !io->json)
        fprintf(stderr, "geo compress: %s: %lld bytes (%s)\n", output, bytes, codec);
    return CLI_EXIT_OK;
}

static int run(int argc, char **argv)
{
    enum { O_QP = 256, O_QT, O_QN, O_CL, O_NN, O_NU };
    static const struct option longopts[] = {
        CLI_LONGOPT_OUTPUT,                   {"qp", required_argument, 0, O_QP},
        {"qt", required_argument, 0, O_QT},   {"qn", required_argument, 0, O_QN},
        {"cl", required_argument, 0, O_CL},   CLI_LONGOPT_FROM,
        {"no-normals", no_argument, 0, O_NN}, {"no-uvs", no_argument, 0, O_NU},
        CLI_LONGOPT_JSON,                     CLI_LONGOPT_QUIET,
        {"draco", no_argument, 0, CLI_OPT_DRACO}, {"meshopt", no_argument, 0, CLI_OPT_MESHOPT},
        {"help", no_argument, 0, 'h'},        {0, 0, 0, 0}};
    cli_io io = {0};
    geo_draco_options o = geo_draco_options_default();
    o.temp_file_hook = cli_track_temp_file;
    uint32_t value;
    bool level = false;
    int c;
    while ((c = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case O_QP:
        case O_QT:
        case O_QN:
            if (!cli_parse_uint("compress", c == O_QP ? "--qp" : c == O_QT ? "--qt" : "--qn", optarg, 1, 30, &value))
                return CLI_EXIT_USAGE;
            *(c == O_QP ? &o.position_bits : c == O_QT ? &o.uv_bits : &o.normal_bits) = (int)value;
            break;
        case O_CL:
            if (!cli_parse_uint("compress", "--cl", optarg, 0, 10, &value))
                return CLI_EXIT_USAGE;
            o.compression_level = value ? (int)value : GEO_DRACO_LEVEL_FASTEST;
            level = true;
            break;
        case O_NN: o.no_normals = true; break;
        case O_NU: o.no_uvs = true; break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("compress", "unknown option");
        }
    }
    const char *output = io.output;
    bool quiet = io.quiet, json = io.json;
    if (optind + 1 != argc || !output)
        return cli_usage_error("compress", "expected one input file and -o OUTPUT");
    geo_format of = geo_format_from_path(output);
    if (of == GEO_FORMAT_GLTF || of == GEO_FORMAT_GLB)
        return compress_gltf(argv[optind], output, &io, &o, level);
    if (io.gltf.meshopt)
        return cli_usage_error("compress", "--meshopt needs a glTF output (.glb or .gltf)");
    if (!geo_draco_available()) {
        fprintf(stderr, "geo compress: Draco support is not built in (GEO_WITH_DRACO=OFF)\n");
        return CLI_EXIT_UNSUPPORTED;
    }
    geo_mesh *mesh;
    geo_read_stats rs;
    int rc = cli_read_mesh("compress", argv[optind], io.from, quiet || json, &mesh, &rs);
    if (rc)
        return rc;
    geo_draco_stats st;
    memset(&st, 0, sizeof st);
    geo_status s = geo_draco_write(output, mesh, &o, &st);
    geo_mesh_destroy(mesh);
    if (s)
        return cli_fail("compress", s);
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "input", argv[optind]);
        cli_json_string(&j, "output", output);
        cli_json_int(&j, "input_bytes", (long long)rs.bytes);
        cli_json_int(&j, "bytes", (long long)st.bytes);
        cli_json_int(&j, "vertices", st.vertices);
        cli_json_int(&j, "triangles", st.triangles);
        cli_json_number(&j, "bits_per_vertex", st.bits_per_vertex);
        cli_json_end(&j);
    }
    if (!quiet)
        fprintf(stderr, "geo compress: %s: %zu bytes, %u vertices, %u triangles, %.2f bits/vertex\n", output,
                st.bytes, st.vertices, st.triangles, st.bits_per_vertex);
    return CLI_EXIT_OK;
}

const geo_cli_command geo_cli_cmd_compress = {"compress", "compress a mesh with Draco (.drc)", run, NULL};
