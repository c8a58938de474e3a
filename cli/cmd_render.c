/* geo render IN -o OUT.png: headless snapshots through the GL renderer
 * (EGL surfaceless, OSMesa fallback; book §7, §12). */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "geo/mesh.h"
#include "geo/raster.h"
#include "geo/scene.h"
#include "geo/shapes.h"
#ifdef GEO_HAVE_RENDER
#include "materials.h"
#include "render.h"
#endif

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo render IN -o OUT.png [options]\n\n"
            "Renders a mesh offscreen (no display needed): Blinn-Phong lighting, back faces\n"
            "culled, depth-tested. The camera frames the bounding box unless --camera is given.\n"
            "Materials are drawn: OBJ/MTL Kd, map_Kd and the Blinn-Phong highlight Ks / Ns;\n"
            "glTF metallic-roughness (base colour, metallic-roughness, occlusion and emissive\n"
            "factors and textures, with the base colour's sampler and KHR_texture_transform)\n"
            "lit by a built-in sky (image-based light), tone mapped, sRGB output;\n"
            "KHR_materials_unlit; times the vertex colours. Textures have MIP maps, trilinear\n"
            "and anisotropic filtering. Alpha: glTF OPAQUE / MASK (alphaCutoff) / BLEND, MTL\n"
            "d or Tr below 1 blends; blended faces are drawn last, back to front in the order\n"
            "of a BSP tree of them, so crossing transparent surfaces come out right. Back\n"
            "faces are culled unless the material is double-sided (glTF doubleSided).\n"
            "A texture that cannot be loaded is a warning and draws as a magenta checker.\n"
            "A mesh without normals gets them from its faces, split where faces meet at more\n"
            "than the crease angle.\n\n"
            "  -o, --output OUT.png  image to write (atomically)\n"
            "  --size WxH         image size (default 512x512)\n"
            "  --view V           camera: iso|front|back|left|right|top|bottom (default iso; Y up);\n"
            "                     or debug view: base|normals|roughness|metallic|uv (unlit: base\n"
            "                     colour, world normals, roughness / metallic as grey, UVs as\n"
            "                     red/green), shaded (default); give --view twice for both\n"
            "  --camera E,T,U     eye, target and up: nine numbers x,y,z,x,y,z,x,y,z\n"
            "  --fov DEG          vertical field of view (default 35)\n"
            "  --shading flat|smooth  face normals or interpolated vertex normals (default smooth)\n"
            "  --wireframe        draw the edges over the surface\n"
            "  --normals          draw vertex normals as short segments\n"
            "  --uv-checker       8x8 checker texture from the UVs (magenta without UVs)\n"
            "  --no-cull          draw back faces too\n"
            "  --no-textures      materials' colours only, without their textures\n"
            "  --texture FILE     a PNG or JPEG for the faces without a material (an OBJ with\n"
            "                     UVs and no MTL, as Spot)\n"
            "  --crease DEG       normals for a mesh without them: split at edges sharper\n"
            "                     than DEG degrees (default 40; 0: smooth everywhere)\n"
            "  --grid             a ground grid under the model (round world spacing)\n"
            "  --axes             an orientation triad in the lower-left corner (X red, Y green, Z blue)\n"
            "  --background R,G,B  background colour, 0..1 each (default 0.32,0.34,0.38)\n"
            "  --samples N        antialiasing samples per pixel (default 4; 0 = off); on a\n"
            "                     software rasteriser (llvmpipe) 4 samples are 2x2 supersampling\n"
            "  --turntable N      N frames rotating about the up axis: OUT_000.png ...\n"
            "  --backend egl|osmesa  GL backend (default: EGL, then OSMesa)\n"
            CLI_HELP_MEMORY_LIMIT
            "                     (the framebuffer: --size x --samples, known from the options: exit 2)\n"
            CLI_HELP_FROM CLI_HELP_JSON CLI_HELP_QUIET CLI_HELP_OLD_FORMAT_FROM
            "\nExit code 4 when no GL backend can start.\n");
}

#ifdef GEO_HAVE_RENDER

static bool parse_size(const char *text, uint32_t *w, uint32_t *h)
{
    char *end;
    unsigned long a = strtoul(text, &end, 10);
    if (end == text || (*end != 'x' && *end != 'X'))
        return false;
    const char *rest = end + 1;
    unsigned long b = strtoul(rest, &end, 10);
    if (end == rest || *end || a < 1 || b < 1 || a > 16384 || b > 16384 || text[0] == '-' || rest[0] == '-')
        return false;
    *w = (uint32_t)a;
    *h = (uint32_t)b;
    return true;
}

static bool parse_camera(const char *text, geo_render_options *o)
{
    float v[9];
    const char *p = text;
    for (int i = 0; i < 9; i++) {
        char *end;
        v[i] = strtof(p, &end);
        if (end == p || !(v[i] == v[i]) || v[i] > 3e38f || v[i] < -3e38f)
            return false;
        p = end;
        if (i < 8) {
            if (*p != ',')
                return false;
            p++;
        }
    }
    if (*p)
        return false;
    memcpy(o->eye, v, sizeof o->eye);
    memcpy(o->target, v + 3, sizeof o->target);
    memcpy(o->up, v + 6, sizeof o->up);
    float dx = v[3] - v[0], dy = v[4] - v[1], dz = v[5] - v[2];
    if (dx * dx + dy * dy + dz * dz == 0.0f || v[6] * v[6] + v[7] * v[7] + v[8] * v[8] == 0.0f)
        return false;
    o->use_camera = true;
    return true;
}

/* "out.png" -> "out_007.png" */
static void frame_path(char *buf, size_t size, const char *path, uint32_t frame)
{
    const char *slash = strrchr(path, '/');
    const char *dot = strrchr(path, '.');
    if (!dot || (slash && dot < slash))
        dot = path + strlen(path);
    snprintf(buf, size, "%.*s_%03u%s", (int)(dot - path), path, frame, dot);
}

/* One context and renderer for a batch of images. */
typedef struct render_target {
    geo_render_context *context;
    geo_renderer *renderer;
} render_target;

static geo_status target_start(render_target *s, geo_render_backend backend, uint32_t w, uint32_t h, uint32_t samples,
                               uint64_t memory_limit)
{
    s->renderer = NULL;
    geo_status st = geo_render_context_create(backend, w, h, samples, memory_limit, &s->context);
    if (st)
        return st;
    st = geo_renderer_create(geo_render_context_gl(s->context), &s->renderer);
    if (st) {
        geo_render_context_destroy(s->context);
        s->context = NULL;
    }
    return st;
}

static void target_stop(render_target *s)
{
    geo_renderer_destroy(s->renderer);
    geo_render_context_destroy(s->context);
}

static geo_status render_to_file(render_target *s, const geo_render_options *o, uint32_t w, uint32_t h, const char *path)
{
    geo_render_context_bind(s->context);
    geo_status st = geo_renderer_draw(s->renderer, o, w, h);
    if (st)
        return st;
    geo_image *img;
    st = geo_render_context_read(s->context, &img);
    if (st)
        return st;
    st = geo_image_write(path, img, GEO_IMAGE_AUTO);
    geo_image_destroy(img);
    return st;
}

/* Normals for meshes that have none: split where faces meet at more than
 * this, so a cylinder's caps and a box's sides stay sharp while curved
 * surfaces (whose neighbouring faces turn by far less) stay smooth. */
#define DEFAULT_CREASE_DEGREES 40.0f

static void print_warning(void *user, const char *message)
{
    (void)user;
    fprintf(stderr, "geo render: warning: %s\n", message);
}

/* The mesh's materials and their textures; for a glTF file the scene is read
 * again for its materials, images and samplers, which the mesh does not keep. */
static int load_materials(const char *path, const char *from, const geo_mesh *mesh, const char *texture,
                          uint64_t memory_limit, bool quiet, geo_render_material_set *out)
{
    geo_format format = GEO_FORMAT_AUTO;
    if (from)
        geo_format_from_name(from, &format);
    else
        format = geo_format_from_path(path);
    geo_scene *scene = NULL;
    if ((format == GEO_FORMAT_GLTF || format == GEO_FORMAT_GLB) && (mesh->material_count > 0 || texture)) {
        geo_read_options ro = geo_read_options_default();
        ro.format = format;
        ro.memory_limit = memory_limit;
        geo_status st = geo_scene_read(path, &ro, &scene, NULL);
        if (st)
            return cli_fail("render", st);
    }
    geo_status st = geo_render_materials_load(mesh, path, scene, texture, memory_limit, quiet ? NULL : print_warning,
                                              NULL, out);
    geo_scene_destroy(scene);
    return st ? cli_fail("render", st) : CLI_EXIT_OK;
}

static int run(int argc, char **argv)
{
    enum { OPT_SIZE = 256, OPT_VIEW, OPT_CAMERA, OPT_FOV, OPT_SHADING, OPT_WIREFRAME, OPT_NORMALS, OPT_UV_CHECKER, OPT_NO_CULL,
           OPT_BACKGROUND, OPT_SAMPLES, OPT_TURNTABLE, OPT_BACKEND, OPT_GRID, OPT_AXES, OPT_NO_TEXTURES, OPT_TEXTURE,
           OPT_CREASE };
    static const struct option longopts[] = {
        CLI_LONGOPT_OUTPUT,                          {"size", required_argument, 0, OPT_SIZE},
        {"view", required_argument, 0, OPT_VIEW},    {"camera", required_argument, 0, OPT_CAMERA},
        {"fov", required_argument, 0, OPT_FOV},      {"shading", required_argument, 0, OPT_SHADING},
        {"wireframe", no_argument, 0, OPT_WIREFRAME}, {"uv-checker", no_argument, 0, OPT_UV_CHECKER},
        {"normals", no_argument, 0, OPT_NORMALS},
        {"no-cull", no_argument, 0, OPT_NO_CULL},    {"background", required_argument, 0, OPT_BACKGROUND},
        {"samples", required_argument, 0, OPT_SAMPLES}, {"turntable", required_argument, 0, OPT_TURNTABLE},
        {"backend", required_argument, 0, OPT_BACKEND}, CLI_LONGOPT_FROM,
        CLI_LONGOPT_OLD_FORMAT,                      CLI_LONGOPT_JSON,
        CLI_LONGOPT_QUIET,
        {"grid", no_argument, 0, OPT_GRID},          {"axes", no_argument, 0, OPT_AXES},
        {"no-textures", no_argument, 0, OPT_NO_TEXTURES}, {"texture", required_argument, 0, OPT_TEXTURE},
        {"crease", required_argument, 0, OPT_CREASE},
        CLI_LONGOPT_MEMORY_LIMIT,
        {"help", no_argument, 0, 'h'},               {0, 0, 0, 0}};
    geo_render_options o = geo_render_options_default();
    geo_render_backend backend = GEO_RENDER_BACKEND_AUTO;
    uint32_t width = 512, height = 512, samples = 4, frames = 0;
    uint64_t memory_limit = CLI_MEMORY_LIMIT_DEFAULT;
    const char *texture = NULL;
    float crease = DEFAULT_CREASE_DEGREES;
    cli_io io = {.old_format = CLI_OLD_FORMAT_FROM};
    int c;
    while ((c = getopt_long(argc, argv, "o:qh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case OPT_SIZE:
            if (!parse_size(optarg, &width, &height))
                return cli_usage_error("render", "--size wants WxH with sides 1..16384, not '%s'", optarg);
            break;
        case OPT_VIEW: /* a camera direction, or what the fragments show: both may be given */
            if (geo_render_debug_from_name(optarg, &o.debug_view) == GEO_OK)
                break;
            if (geo_render_view_from_name(optarg, &o.view))
                return cli_usage_error("render", "--view: '%s' is neither a camera (iso, front, back, left, right, "
                                                 "top, bottom) nor a debug view (shaded, base, normals, roughness, "
                                                 "metallic, uv)", optarg);
            break;
        case OPT_CAMERA:
            if (!parse_camera(optarg, &o))
                return cli_usage_error("render", "--camera wants eye,target,up as nine finite numbers "
                                                 "with eye != target and up != 0");
            break;
        case OPT_FOV:
            if (!cli_parse_float("render", "--fov", optarg, &o.fov_degrees))
                return CLI_EXIT_USAGE;
            if (!(o.fov_degrees >= 1.0f && o.fov_degrees <= 170.0f))
                return cli_usage_error("render", "--fov must be between 1 and 170 degrees");
            break;
        case OPT_SHADING:
            if (geo_render_shading_from_name(optarg, &o.shading))
                return cli_usage_error("render", "--shading: %s", geo_last_error());
            break;
        case OPT_WIREFRAME: o.wireframe = true; break;
        case OPT_UV_CHECKER: o.uv_checker = true; break;
        case OPT_NORMALS: o.normals = true; break;
        case OPT_NO_CULL: o.no_cull = true; break;
        case OPT_GRID: o.grid = true; break;
        case OPT_AXES: o.axes = true; break;
        case OPT_NO_TEXTURES: o.no_textures = true; break;
        case OPT_TEXTURE: texture = optarg; break;
        case OPT_CREASE:
            if (!cli_parse_float("render", "--crease", optarg, &crease))
                return CLI_EXIT_USAGE;
            if (!(crease >= 0.0f && crease <= 180.0f))
                return cli_usage_error("render", "--crease must be between 0 and 180 degrees");
            break;
        case OPT_BACKGROUND:
            if (!cli_parse_vec3("render", "--background", optarg, o.background))
                return CLI_EXIT_USAGE;
            for (int k = 0; k < 3; k++)
                if (!(o.background[k] >= 0.0f && o.background[k] <= 1.0f))
                    return cli_usage_error("render", "--background components must be in 0..1");
            o.has_background = true;
            break;
        case OPT_SAMPLES:
            if (!cli_parse_uint("render", "--samples", optarg, 0, 64, &samples))
                return CLI_EXIT_USAGE;
            break;
        case OPT_TURNTABLE:
            if (!cli_parse_uint("render", "--turntable", optarg, 1, 3600, &frames))
                return CLI_EXIT_USAGE;
            break;
        case OPT_BACKEND:
            if (geo_render_backend_from_name(optarg, &backend))
                return cli_usage_error("render", "--backend: %s", geo_last_error());
            break;
        case CLI_OPT_MEMORY_LIMIT:
            if (!cli_parse_memory_limit("render", optarg, &memory_limit))
                return CLI_EXIT_USAGE;
            break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("render", "unknown option");
        }
    }
    /* The framebuffer as the context will size it, from the options alone:
     * over the limit it is a bad option value. */
    if (geo_check_memory(geo_render_framebuffer_bytes(width, height, samples), memory_limit, "--size %ux%u with --samples %u needs a framebuffer", width,
                         height, samples))
        return cli_usage_error("render", "%s", geo_last_error());
    const char *output = io.output;
    bool json = io.json, quiet = io.quiet;
    if (optind + 1 != argc)
        return cli_usage_error("render", "expected exactly one input file");
    if (!output)
        return cli_usage_error("render", "missing -o OUT.png");
    if (strcmp(output, "-") == 0 && frames)
        return cli_usage_error("render", "--turntable writes several files; give a file name");

    double t0 = geo_cpu_seconds(); /* the whole process, GL driver threads included */
    geo_mesh *mesh;
    int rc = cli_read_mesh("render", argv[optind], io.from, quiet || json, &mesh, NULL);
    if (rc)
        return rc;
    if (mesh->face_count == 0) {
        fprintf(stderr, "geo render: %s: no faces to draw\n", argv[optind]);
        geo_mesh_destroy(mesh);
        return CLI_EXIT_DATA;
    }
    geo_status st = GEO_OK;
    if (!mesh->normals) {
        geo_normal_options no = geo_normal_options_default();
        no.crease_angle_degrees = crease;
        st = geo_mesh_compute_normals(mesh, &no);
        if (st) {
            geo_mesh_destroy(mesh);
            return cli_fail("render", st);
        }
    }
    geo_render_material_set materials;
    rc = load_materials(argv[optind], io.from, mesh, texture, memory_limit, quiet || json, &materials);
    if (rc) {
        geo_mesh_destroy(mesh);
        return rc;
    }
    double t_read = geo_cpu_seconds();
    render_target s;
    st = target_start(&s, backend, width, height, samples, memory_limit);
    if (st) {
        geo_render_materials_free(&materials);
        geo_mesh_destroy(mesh);
        return cli_fail("render", st);
    }
    double t_context = geo_cpu_seconds();
    if (materials.count) {
        st = geo_renderer_set_materials(s.renderer, materials.materials, materials.count);
        if (st == GEO_ERR_LIMIT) { /* that texture draws the fallback; the rest is fine */
            if (!quiet && !json)
                fprintf(stderr, "geo render: warning: %s\n", geo_last_error());
            st = GEO_OK;
        }
    }
    uint32_t material_count = materials.count, textures = materials.textures, missing = materials.missing;
    geo_render_materials_free(&materials); /* the GPU has the texels */
    if (!st)
        st = geo_renderer_upload(s.renderer, mesh);
    double t_upload = geo_cpu_seconds();
    uint64_t triangles = geo_mesh_triangle_count(mesh);
    geo_render_upload_stats upload_stats;
    geo_renderer_upload_stats(s.renderer, &upload_stats);
    /* The GPU has its copy: the memory goes back before the draw needs its own. */
    geo_mesh_destroy(mesh);
    mesh = NULL;
    uint32_t written = 0;
    for (uint32_t f = 0; !st && f < (frames ? frames : 1); f++) {
        char path[4096];
        if (frames) {
            frame_path(path, sizeof path, output, f);
            o.spin_degrees = 360.0f * (float)f / (float)frames;
        } else {
            snprintf(path, sizeof path, "%s", output);
        }
        st = render_to_file(&s, &o, width, height, path);
        if (!st)
            written++;
    }
    double t_done = geo_cpu_seconds();
    geo_render_backend used = geo_render_context_backend(s.context);
    char renderer_name[256];
    snprintf(renderer_name, sizeof renderer_name, "%s", geo_render_context_renderer(s.context));
    target_stop(&s);
    if (st)
        return cli_fail("render", st);
    if (json) {
        cli_json j;
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "output", output);
        cli_json_int(&j, "width", width);
        cli_json_int(&j, "height", height);
        cli_json_int(&j, "frames", written);
        cli_json_int(&j, "triangles", (long long)triangles);
        cli_json_int(&j, "materials", material_count);
        cli_json_int(&j, "textures", textures);
        cli_json_int(&j, "textures_missing", missing);
        cli_json_bool(&j, "reordered", upload_stats.reordered);
        cli_json_number(&j, "acmr_before", upload_stats.acmr_before);
        cli_json_number(&j, "acmr_after", upload_stats.acmr_after);
        cli_json_string(&j, "backend", geo_render_backend_name(used));
        cli_json_string(&j, "renderer", renderer_name);
        cli_json_number(&j, "read_cpu_seconds", t_read - t0);
        cli_json_number(&j, "context_cpu_seconds", t_context - t_read);
        cli_json_number(&j, "upload_cpu_seconds", t_upload - t_context);
        cli_json_number(&j, "draw_cpu_seconds", t_done - t_upload);
        cli_json_end(&j);
    }
    if (!quiet)
        fprintf(stderr, "geo render: %s: %u image%s %ux%u, %llu triangles, %s (%s), %.2f CPU-s\n", output, written,
                written == 1 ? "" : "s", width, height, (unsigned long long)triangles,
                geo_render_backend_name(used), renderer_name, t_done - t0);
    return CLI_EXIT_OK;
}

/* `geo demo`: a few generated shapes shaded in each mode. */
static int demo(const char *dir, FILE *log)
{
    static const struct {
        const char *file;
        geo_shape_kind kind;
        geo_render_shading shading;
        bool wireframe, checker;
        const char *what;
    } items[] = {
        {"render_torus.png", GEO_SHAPE_TORUS, GEO_SHADING_SMOOTH, false, false, "torus, smooth Blinn-Phong"},
        {"render_icosphere_wire.png", GEO_SHAPE_ICOSPHERE, GEO_SHADING_FLAT, true, false,
         "icosphere level 3, flat shading with wireframe"},
        {"render_sphere_uv.png", GEO_SHAPE_SPHERE, GEO_SHADING_SMOOTH, false, true, "UV sphere, UV checker"},
        {"render_cylinder.png", GEO_SHAPE_CYLINDER, GEO_SHADING_FLAT, true, false, "capped cylinder, flat + wire"},
    };
    render_target s;
    geo_status st = target_start(&s, GEO_RENDER_BACKEND_AUTO, 384, 384, 4, 0);
    if (st) {
        fprintf(log, "render: skipped, %s\n", geo_last_error());
        return CLI_EXIT_OK;
    }
    int rc = CLI_EXIT_OK;
    for (size_t i = 0; i < sizeof items / sizeof items[0] && !rc; i++) {
        geo_mesh *mesh = NULL;
        st = geo_shape_create(items[i].kind, NULL, &mesh);
        if (!st)
            st = geo_renderer_upload(s.renderer, mesh);
        char path[4096];
        cli_path(path, sizeof path, dir, items[i].file);
        if (!st) {
            geo_render_options o = geo_render_options_default();
            o.shading = items[i].shading;
            o.wireframe = items[i].wireframe;
            o.uv_checker = items[i].checker;
            st = render_to_file(&s, &o, 384, 384, path);
        }
        if (st)
            rc = cli_fail("render", st);
        else
            fprintf(log, "%s: %s (%u triangles)\n", path, items[i].what, mesh->face_count);
        geo_mesh_destroy(mesh);
    }
    target_stop(&s);
    return rc;
}

#else /* !GEO_HAVE_RENDER */

static int run(int argc, char **argv)
{
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            return CLI_EXIT_OK;
        }
    fprintf(stderr, "geo render: built without the renderer (GEO_WITH_VIEWER=OFF or no EGL/OSMesa headers)\n");
    return CLI_EXIT_UNSUPPORTED;
}
#define demo NULL

#endif

const geo_cli_command geo_cli_cmd_render = {"render", "render a mesh to a PNG offscreen (EGL or OSMesa)", run, demo};
