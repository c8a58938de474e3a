/* geo uv IN --map ... -o OUT: generate texture coordinates (§10.2). */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/noise.h"
#include "geo/scene.h"
#include "geo/raster.h"
#include "geo/shapes.h"
#include "geo/uv.h"

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo uv IN --map planar|cylindrical|spherical|box|lscm -o OUT [options]\n\n"
            "Generates texture coordinates by projecting the mesh onto a plane, cylinder, sphere\n"
            "or box. Faces across the 0/2pi cut get duplicated vertices, pole vertices one\n"
            "duplicate per face, so every face spans less than half the texture.\n\n"
            "  --map M            projection (default: spherical)\n"
            "  --axis A           x, y, z or X,Y,Z: pole axis / planar direction (default z)\n"
            "  --center X,Y,Z     centre of the projection (default: bounding-box centre)\n"
            "  --scale S          repeat the texture S times (or SU,SV)\n"
            "  --offset U,V       shift the coordinates\n"
            "  --no-seams         raw coordinates, no duplication (to inspect the problem)\n"
            CLI_HELP_OUTPUT CLI_HELP_FROM CLI_HELP_TO CLI_HELP_GLTF
            "  --json             statistics as JSON on stdout: duplicated_vertices, max_u_span,\n"
            "                     max_v_span, stretch_l2, stretch_linf, ...\n"
            CLI_HELP_QUIET
            "Vertices on the axis of a cylindrical or spherical map (poles, cap centres) take the\n"
            "mean s of each incident face's other corners.\n"
            "glTF to glTF keeps the scene (nodes, transforms, instancing, materials, textures,\n"
            "samplers, names): each primitive is mapped in its own coordinates (the centre is\n"
            "its bounding box's), a mesh shared by several nodes once; --json then gives the\n"
            "sums of the counts and the worst primitive's spans and stretch. Skins, morph\n"
            "targets and the animations of morph weights are dropped, named in a warning (geo\n"
            "convert keeps them); animations that only move nodes are kept.\n");
}

static bool parse_axis(const char *text, float out[3])
{
    out[0] = out[1] = out[2] = 0;
    if (strlen(text) == 1 && strchr("xyzXYZ", text[0]) && text[0]) {
        out[(text[0] | 0x20) - 'x'] = 1;
        return true;
    }
    if (!cli_parse_vec3("uv", "--axis", text, out))
        return false;
    if (out[0] == 0 && out[1] == 0 && out[2] == 0) {
        cli_usage_error("uv", "--axis: the direction must not be zero");
        return false;
    }
    return true;
}

static bool parse_pair(const char *option, const char *text, float out[2], float fallback)
{
    char a[64];
    const char *comma = strchr(text, ',');
    if (!comma) {
        if (!cli_parse_float("uv", option, text, &out[0]))
            return false;
        out[1] = out[0];
        (void)fallback;
        return true;
    }
    size_t n = (size_t)(comma - text);
    if (n >= sizeof a)
        n = sizeof a - 1;
    memcpy(a, text, n);
    a[n] = '\0';
    return cli_parse_float("uv", option, a, &out[0]) && cli_parse_float("uv", option, comma + 1, &out[1]);
}

static void print_stats(const geo_uv_stats *st, bool json)
{
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_int(&j, "vertices_in", st->vertices_before);
        cli_json_int(&j, "vertices_out", st->vertices_after);
        cli_json_int(&j, "duplicated_vertices", st->duplicated_vertices);
        cli_json_int(&j, "seam_vertices", st->seam_vertices);
        cli_json_int(&j, "pole_vertices", st->pole_vertices);
        cli_json_int(&j, "seam_faces", st->seam_faces);
        cli_json_number(&j, "max_u_span", st->max_u_span);
        cli_json_number(&j, "max_v_span", st->max_v_span);
        cli_json_number(&j, "stretch_l2", st->stretch_l2);
        cli_json_number(&j, "stretch_linf", st->stretch_linf);
        cli_json_number(&j, "area_distortion", st->area_distortion);
        cli_json_int(&j, "flipped_faces", st->flipped_faces);
        cli_json_end(&j);
    } else {
        fprintf(stderr,
                "geo uv: %u -> %u vertices (%u duplicated: %u on the seam, %u poles), max span %.3g x %.3g,\n"
                "        stretch L2 %.4g, Linf %.4g, area distortion %.4g\n",
                st->vertices_before, st->vertices_after, st->duplicated_vertices, st->seam_vertices,
                st->pole_vertices, st->max_u_span, st->max_v_span, st->stretch_l2, st->stretch_linf,
                st->area_distortion);
    }
}

typedef struct uv_scene_run {
    const geo_uv_options *options;
    geo_uv_stats total;
} uv_scene_run;

static double max_of(double a, double b)
{
    return a > b ? a : b;
}

static geo_status uv_primitive(geo_mesh *mesh, uint32_t index, void *user)
{
    uv_scene_run *r = user;
    geo_uv_stats st;
    geo_status s = geo_mesh_generate_uvs(mesh, r->options, &st);
    if (s)
        return s;
    geo_uv_stats *t = &r->total;
    if (index == 0) {
        *t = st;
        return GEO_OK;
    }
    t->vertices_before += st.vertices_before;
    t->vertices_after += st.vertices_after;
    t->duplicated_vertices += st.duplicated_vertices;
    t->seam_vertices += st.seam_vertices;
    t->pole_vertices += st.pole_vertices;
    t->seam_faces += st.seam_faces;
    t->pierced_faces += st.pierced_faces;
    t->axis_points += st.axis_points;
    t->flipped_faces += st.flipped_faces;
    t->degenerate_uv_faces += st.degenerate_uv_faces;
    t->max_u_span = max_of(t->max_u_span, st.max_u_span);
    t->max_v_span = max_of(t->max_v_span, st.max_v_span);
    t->stretch_l2 = max_of(t->stretch_l2, st.stretch_l2);
    t->stretch_linf = max_of(t->stretch_linf, st.stretch_linf);
    t->area_distortion = max_of(t->area_distortion, st.area_distortion);
    return GEO_OK;
}

static int uv_scene(const char *input, const cli_io *io, const geo_uv_options *o)
{
    geo_scene *scene;
    int rc = cli_read_scene("uv", input, io->from, io->quiet, 0, &scene);
    if (rc)
        return rc;
    geo_scene_extras *extras; /* what refers to vertices dropped (named in a warning), node animations kept */
    cli_scene_extras("uv", input, false, io->quiet, &extras);
    uv_scene_run r;
    memset(&r, 0, sizeof r);
    r.options = o;
    cli_scene_counts n;
    rc = cli_scene_each_primitive("uv", scene, uv_primitive, &r, &n);
    if (!rc)
        rc = cli_write_scene_from("uv", input, io->output, io, scene, extras, NULL);
    if (!rc && (io->json || !io->quiet))
        print_stats(&r.total, io->json);
    geo_scene_extras_destroy(extras);
    geo_scene_destroy(scene);
    return rc;
}

static int run(int argc, char **argv)
{
    enum { O_MAP = 256, O_AXIS, O_CENTER, O_SCALE, O_OFFSET, O_NOSEAMS };
    static const struct option longopts[] = {
        CLI_LONGOPT_OUTPUT,                     {"map", required_argument, 0, O_MAP},
        {"axis", required_argument, 0, O_AXIS}, {"center", required_argument, 0, O_CENTER},
        {"scale", required_argument, 0, O_SCALE}, {"offset", required_argument, 0, O_OFFSET},
        {"no-seams", no_argument, 0, O_NOSEAMS}, CLI_LONGOPT_FROM,
        CLI_LONGOPT_TO, CLI_LONGOPT_JSON,
        CLI_LONGOPT_QUIET, CLI_LONGOPT_GLTF, {"help", no_argument, 0, 'h'}, {0, 0, 0, 0}};
    geo_uv_options o = geo_uv_options_default();
    o.map = GEO_UV_SPHERICAL;
    cli_io io = {0};
    int c;
    while ((c = getopt_long(argc, argv, "o:jqh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case O_MAP:
            if (geo_uv_map_from_name(optarg, &o.map))
                return cli_usage_error("uv", "--map: %s", geo_last_error());
            break;
        case O_AXIS:
            if (!parse_axis(optarg, o.axis))
                return CLI_EXIT_USAGE;
            break;
        case O_CENTER:
            if (!cli_parse_vec3("uv", "--center", optarg, o.center))
                return CLI_EXIT_USAGE;
            o.has_center = true;
            break;
        case O_SCALE:
            if (!parse_pair("--scale", optarg, o.scale, 1))
                return CLI_EXIT_USAGE;
            if (o.scale[0] == 0 || o.scale[1] == 0)
                return cli_usage_error("uv", "--scale: must not be zero");
            break;
        case O_OFFSET:
            if (!parse_pair("--offset", optarg, o.offset, 0))
                return CLI_EXIT_USAGE;
            break;
        case O_NOSEAMS: o.no_seams = true; break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("uv", "unknown option");
        }
    }
    const char *output = io.output;
    bool json = io.json, quiet = io.quiet;
    if (optind + 1 != argc || !output)
        return cli_usage_error("uv", "expected one input file and -o OUTPUT");
    int bad = cli_gltf_check("uv", &io, output);
    if (bad)
        return bad;
    if (cli_scene_route(argv[optind], io.from, output, io.to))
        return uv_scene(argv[optind], &io, &o);
    geo_mesh *mesh;
    int rc = cli_read_mesh("uv", argv[optind], io.from, quiet, &mesh, NULL);
    if (rc)
        return rc;
    geo_uv_stats st;
    geo_status s = geo_mesh_generate_uvs(mesh, &o, &st);
    if (s) {
        geo_mesh_destroy(mesh);
        return cli_fail("uv", s);
    }
    geo_write_options wo = geo_write_options_default(); /* maps relative to the input: copied beside */
    wo.source_path = strcmp(argv[optind], "-") ? argv[optind] : NULL;
    geo_gltf_write_options go;
    cli_gltf_apply(&io, &go);
    rc = cli_write_mesh_gltf("uv", output, io.to, mesh, &wo, &go);
    if (!rc && (json || !quiet))
        print_stats(&st, json);
    geo_mesh_destroy(mesh);
    return rc;
}

/* A colour for a normalised height h in [0, 1] at latitude lat (0 at the
 * equator, 1 at the poles): sea, beach, lowland, mountain, snow, and ice caps. */
static void planet_colour(float h, float lat, unsigned char rgb[3])
{
    static const struct {
        float h;
        unsigned char c[3];
    } ramp[] = {{0.0f, {8, 24, 80}},      {0.52f, {40, 100, 170}}, {0.53f, {210, 200, 140}},
                {0.56f, {60, 130, 50}},   {0.72f, {110, 140, 60}}, {0.82f, {120, 95, 70}},
                {0.92f, {235, 235, 240}}, {1.0f, {255, 255, 255}}};
    if (lat + 0.25f * h > 0.93f) { /* ice caps, ragged by the height */
        rgb[0] = rgb[1] = 240;
        rgb[2] = 250;
        return;
    }
    size_t k = 1;
    while (k + 1 < sizeof ramp / sizeof ramp[0] && h > ramp[k].h)
        k++;
    float t = (h - ramp[k - 1].h) / (ramp[k].h - ramp[k - 1].h);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    for (int c = 0; c < 3; c++)
        rgb[c] = (unsigned char)(ramp[k - 1].c[c] + t * (ramp[k].c[c] - ramp[k - 1].c[c]) + 0.5f);
}

/* A 2:1 planet texture from periodic fBm (§13.5): the noise wraps in x, so
 * the sphere's u = 0/1 seam does not show. */
static int planet_texture(uint32_t width, uint32_t height, geo_image **out)
{
    *out = NULL;
    float *h = malloc((size_t)width * height * sizeof *h);
    if (!h) {
        fprintf(stderr, "geo uv: out of memory for the planet texture\n");
        return CLI_EXIT_DATA;
    }
    geo_fbm_options fo = geo_fbm_options_default();
    fo.octaves = 7;
    fo.period = 6;
    const float dx = 6.0f / (float)width;
    geo_status s = geo_fbm2_grid(NULL, 0.5f * dx, dx, 0.5f * dx, dx, width, height, &fo, 11, h, width);
    geo_image *img = NULL;
    if (!s)
        s = geo_image_create(NULL, width, height, 3, GEO_PIXEL_U8, 0, &img);
    if (!s) {
        float lo = h[0], hi = h[0];
        for (size_t i = 1; i < (size_t)width * height; i++) {
            lo = h[i] < lo ? h[i] : lo;
            hi = h[i] > hi ? h[i] : hi;
        }
        for (uint32_t y = 0; y < height; y++) {
            unsigned char *row = geo_image_row(img, y);
            float lat = fabsf(((float)y + 0.5f) / (float)height - 0.5f) * 2;
            for (uint32_t x = 0; x < width; x++)
                planet_colour((h[(size_t)y * width + x] - lo) / (hi - lo), lat, row + 3 * x);
        }
    }
    free(h);
    if (s) {
        geo_image_destroy(img);
        return cli_fail("uv", s);
    }
    *out = img;
    return CLI_EXIT_OK;
}

/* A UV sphere (seams split, so every face has continuous UVs) wearing the
 * planet texture through an MTL file: uv_planet.obj, .mtl and .png. */
static int demo_textured(const char *dir, FILE *log)
{
    char path[4096];
    geo_image *img;
    int rc = planet_texture(512, 256, &img);
    if (rc)
        return rc;
    geo_status s = geo_image_write(cli_path(path, sizeof path, dir, "uv_planet.png"), img, GEO_IMAGE_PNG);
    geo_image_destroy(img);
    if (s)
        return cli_fail("uv", s);
    geo_shape_options so = geo_shape_options_default();
    so.segments = 64;
    so.seams = true;
    geo_mesh *mesh = NULL;
    s = geo_shape_create(GEO_SHAPE_SPHERE, &so, &mesh);
    geo_material m;
    geo_material_init(&m);
    m.name = "planet";
    m.map_diffuse = "uv_planet.png";
    m.diffuse[0] = m.diffuse[1] = m.diffuse[2] = 1;
    uint32_t id = 0;
    if (!s)
        s = geo_mesh_add_material(mesh, &m, &id);
    if (s) {
        geo_mesh_destroy(mesh);
        return cli_fail("uv", s);
    }
    /* No call assigns faces to a material after they are built; the array is
     * the mesh's public field, sized to its face capacity as libgeo keeps it. */
    if (!mesh->face_materials &&
        !(mesh->face_materials = malloc((size_t)(mesh->face_capacity ? mesh->face_capacity : 1) * sizeof(uint32_t)))) {
        geo_mesh_destroy(mesh);
        fprintf(stderr, "geo uv: out of memory\n");
        return CLI_EXIT_DATA;
    }
    for (uint32_t f = 0; f < mesh->face_count; f++)
        mesh->face_materials[f] = id;
    rc = cli_write_mesh("uv", cli_path(path, sizeof path, dir, "uv_planet.obj"), NULL, mesh, NULL);
    if (!rc)
        fprintf(log, "uv_planet.obj: UV sphere (%u triangles) textured through uv_planet.mtl (map_Kd uv_planet.png: "
                     "a 512x256 planet geo made from tileable fBm noise, seamless at u = 0/1)\n",
                mesh->face_count);
    geo_mesh_destroy(mesh);
    return rc;
}

/* `geo demo`: a sphere and a torus mapped from scratch, seams and poles handled. */
static int demo(const char *dir, FILE *log)
{
    static const struct {
        const char *file;
        geo_shape_kind kind;
        geo_uv_map map;
        const char *what;
    } items[] = {
        {"uv_sphere_spherical.obj", GEO_SHAPE_SPHERE, GEO_UV_SPHERICAL, "UV sphere re-mapped spherically"},
        {"uv_torus_cylindrical.obj", GEO_SHAPE_TORUS, GEO_UV_CYLINDRICAL, "torus mapped cylindrically"},
        {"uv_cylinder_box.obj", GEO_SHAPE_CYLINDER, GEO_UV_BOX, "capped cylinder box-mapped into a 3x2 atlas"},
    };
    for (size_t i = 0; i < sizeof items / sizeof items[0]; i++) {
        geo_shape_options so = geo_shape_options_default();
        geo_mesh *mesh;
        geo_status s = geo_shape_create(items[i].kind, &so, &mesh);
        if (s)
            return cli_fail("uv", s);
        geo_mesh_drop_attributes(mesh, GEO_ATTR_UV);
        geo_uv_options o = geo_uv_options_default();
        o.map = items[i].map;
        geo_uv_stats st;
        s = geo_mesh_generate_uvs(mesh, &o, &st);
        char path[4096];
        int rc = s ? cli_fail("uv", s)
                   : cli_write_mesh("uv", cli_path(path, sizeof path, dir, items[i].file), NULL, mesh, NULL);
        if (!rc)
            fprintf(log, "  %s: %s, %u duplicated vertices, max face span %.2f x %.2f of the texture\n", path,
                    items[i].what, st.duplicated_vertices, st.max_u_span, st.max_v_span);
        geo_mesh_destroy(mesh);
        if (rc)
            return rc;
    }
    return demo_textured(dir, log);
}

const geo_cli_command geo_cli_cmd_uv = {"uv", "generate texture coordinates with seam and pole duplication", run,
                                        demo};
