/* geo terrain: heightmaps from fractal, spectral and noise generators
 * (§9.2, §9.6), optional erosion, a grid or geomipmapped LOD mesh (§13.10). */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/raster.h"
#include "geo/terrain.h"

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo terrain --method M --size N [options] -o OUT.(png|pgm|pfm|r16|r32)\n\n"
            "Generates a heightmap. Methods: midpoint (1D profile), diamond-square, square-square,\n"
            "fft, perlin, simplex, fbm, ridged, turbulence.\n\n"
            "  --method M         generator (default fft)\n"
            "  --size N           side in samples; diamond-square/midpoint need 2^n+1, square-square\n"
            "                     2^n, fft an even size: other sizes are rounded up with a warning\n"
            "  --strict-size      reject such sizes instead of rounding\n"
            "  --seed S           random seed (default 1)\n"
            "  --beta B           power spectrum falls as 1/|f|^B: fft (default 2), diamond-square\n"
            "                     (2..4.5) and square-square (2..6) (default 4, i.e. 2H + 2)\n"
            "  --roughness H      midpoint/diamond-square/square-square: Hurst exponent (default 1; 0.5 in 1D);\n"
            "                     for diamond-square and square-square the same as --beta 2H+2\n"
            "  --pyramid          square-square: also write every level k of its resolution pyramid\n"
            "                     (2^k x 2^k) to OUT_k.ext beside -o OUT.ext\n"
            "  --frequency F      noise: base cells across the map (default 8)\n"
            "  --octaves K --lacunarity L --gain G  noise octaves (default 6, 2, 0.5)\n"
            "  --tile             seamless: diamond-square wrap, periodic noise (fft and\n"
            "                     square-square always tile)\n"
            "  --erode thermal|hydraulic --iterations I  erosion (iterations, or droplets for hydraulic)\n"
            "  -o, --output OUT   heightmap: .png/.pgm/.r16 16-bit normalised to min..max, .pfm/.r32 raw floats\n"
            "  --mesh OUT         grid mesh with normals and UVs (heights normalised to 0..--height)\n"
            CLI_HELP_TO
            "                     (of the --mesh file)\n"
            "  --height H         mesh height of the highest sample (default size/8)\n"
            "  --lod-eye X,Y,Z    build the geomipmapped LOD mesh for a camera at X,Y,Z instead\n"
            "  --lod-error E      allowed screen-space error in pixels (default 1, 1080p, 60 degrees)\n"
            "  --patch P          LOD patch size, 2^p+1 (default 33)\n"
            CLI_HELP_THREADS
            CLI_HELP_MEMORY_LIMIT
            "                     (the heightmap and --mesh sizes come from --size alone: exit 2)\n"
            "  --json             statistics as JSON on stdout: size, min, max, mean, beta_measured,\n"
            "                     seconds\n"
            CLI_HELP_QUIET);
}

typedef struct terrain_args {
    geo_terrain_options gen;
    const char *output, *mesh, *erode;
    const char *mesh_to; /* --to: the --mesh file's format, NULL for its extension */
    uint32_t iterations, patch;
    float height, lod_error, eye[3];
    bool lod, json, quiet, have_height, pyramid;
} terrain_args;

static bool is_periodic(const terrain_args *a)
{
    return a->gen.method == GEO_TERRAIN_FFT || a->gen.method == GEO_TERRAIN_SQUARE_SQUARE || a->gen.tile;
}

static int write_heightmap(const char *path, const geo_heightfield *f, const geo_heightfield_summary *sum)
{
    geo_image_format format = geo_image_format_from_path(path);
    const char *dot = strrchr(path, '.');
    bool floats = format == GEO_IMAGE_PFM || (dot && (!strcmp(dot, ".r32") || !strcmp(dot, ".R32")));
    if (format == GEO_IMAGE_AUTO)
        return cli_usage_error("terrain", "%s: unknown heightmap format (use .png, .pgm, .pfm, .r16, .r32)", path);
    geo_image *im;
    geo_status s = geo_image_from_floats(f->data, f->width, f->height, sum->min, sum->max,
                                         floats ? GEO_PIXEL_F32 : GEO_PIXEL_U16, &im);
    if (!s)
        s = geo_image_write(path, im, format);
    geo_image_destroy(im);
    return s ? cli_fail("terrain", s) : CLI_EXIT_OK;
}

/* The LOD mesh needs (2^n + 1)^2: a periodic 2^n field gains its wrapped row and column. */
static geo_status lod_field(const terrain_args *a, const geo_heightfield *f, geo_heightfield **out, bool *copied)
{
    *copied = false;
    uint32_t p = (a->patch ? a->patch : 33) - 1;
    if (f->width == f->height && (f->width - 1) % p == 0) {
        *out = (geo_heightfield *)f;
        return GEO_OK;
    }
    if (!(is_periodic(a) && f->width == f->height && f->width % p == 0)) {
        fprintf(stderr, "geo terrain: the LOD mesh needs a size of k*%u + 1 (e.g. 2^n + 1)\n", p);
        return GEO_ERR_INVALID_ARGUMENT;
    }
    geo_heightfield *g;
    geo_status s = geo_heightfield_create(NULL, f->width + 1, f->height + 1, 0, &g);
    if (s)
        return s;
    for (uint32_t y = 0; y <= f->height; y++)
        for (uint32_t x = 0; x <= f->width; x++)
            g->data[(size_t)y * g->width + x] = f->data[(size_t)(y % f->height) * f->width + x % f->width];
    *out = g;
    *copied = true;
    return GEO_OK;
}

static int write_mesh(const terrain_args *a, geo_heightfield *f, const geo_heightfield_summary *sum, cli_json *j)
{
    /* Normalise a copy to 0..height so the mesh has sensible proportions. */
    geo_heightfield *n;
    geo_status s = geo_heightfield_create(NULL, f->width, f->height, 0, &n);
    if (s)
        return cli_fail("terrain", s);
    memcpy(n->data, f->data, (size_t)f->width * f->height * sizeof(float));
    (void)sum;
    geo_heightfield_normalize(n, 0.0f, 1.0f);
    float height = a->have_height ? a->height : (float)f->width / 8.0f;
    geo_mesh *m = NULL;
    geo_terrain_lod_stats st;
    if (a->lod) {
        geo_heightfield *g;
        bool copied;
        s = lod_field(a, n, &g, &copied);
        if (!s) {
            geo_terrain_lod_options o;
            memset(&o, 0, sizeof o);
            memcpy(o.eye, a->eye, sizeof o.eye);
            o.pixel_error = a->lod_error;
            o.patch_size = a->patch;
            o.mesh.height_scale = height;
            o.mesh.memory_limit = a->gen.memory_limit;
            s = geo_terrain_lod_mesh(g, &o, &m, &st, NULL, NULL);
            if (copied)
                geo_heightfield_destroy(g);
        }
    } else {
        geo_terrain_mesh_options o = {.cell_size = 1.0f, .height_scale = height, .memory_limit = a->gen.memory_limit};
        s = geo_heightfield_to_mesh(n, &o, &m);
    }
    geo_heightfield_destroy(n);
    if (s)
        return cli_fail("terrain", s);
    int rc = cli_write_mesh("terrain", a->mesh, a->mesh_to, m, NULL);
    if (!rc && j) {
        cli_json_object_begin(j, "mesh");
        cli_json_string(j, "file", a->mesh);
        cli_json_int(j, "vertices", m->vertex_count);
        cli_json_int(j, "triangles", m->face_count);
        if (a->lod) {
            cli_json_int(j, "full_triangles", st.full_triangles);
            cli_json_int(j, "patches", st.patches);
            cli_json_array_begin(j, "patches_per_level");
            for (uint32_t l = 0; l < st.levels; l++)
                cli_json_int(j, NULL, st.level_histogram[l]);
            cli_json_array_end(j);
            cli_json_number(j, "max_error_bound", st.max_error_bound);
        }
        cli_json_object_end(j);
    }
    if (!rc && !a->quiet && !a->json) {
        if (a->lod)
            fprintf(stderr, "  LOD mesh %s: %u triangles (full grid %u), %u patches, error bound %g\n", a->mesh,
                    m->face_count, st.full_triangles, st.patches, (double)st.max_error_bound);
        else
            fprintf(stderr, "  mesh %s: %u vertices, %u triangles\n", a->mesh, m->vertex_count, m->face_count);
    }
    geo_mesh_destroy(m);
    return rc;
}

static int parse(int argc, char **argv, terrain_args *a)
{
    enum { O_METHOD = 256, O_SIZE, O_SEED, O_BETA, O_ROUGH, O_FREQ, O_OCT, O_LAC, O_GAIN, O_TILE, O_ERODE, O_ITER,
           O_MESH, O_HEIGHT, O_EYE, O_LODERR, O_PATCH, O_STRICT, O_PYRAMID };
    static const struct option longopts[] = {
        {"method", required_argument, 0, O_METHOD}, {"size", required_argument, 0, O_SIZE},
        {"seed", required_argument, 0, O_SEED},     {"beta", required_argument, 0, O_BETA},
        {"roughness", required_argument, 0, O_ROUGH}, {"frequency", required_argument, 0, O_FREQ},
        {"octaves", required_argument, 0, O_OCT},   {"lacunarity", required_argument, 0, O_LAC},
        {"gain", required_argument, 0, O_GAIN},     {"tile", no_argument, 0, O_TILE},
        {"erode", required_argument, 0, O_ERODE},   {"iterations", required_argument, 0, O_ITER},
        {"mesh", required_argument, 0, O_MESH},     {"height", required_argument, 0, O_HEIGHT},
        {"lod-eye", required_argument, 0, O_EYE},   {"lod-error", required_argument, 0, O_LODERR},
        {"patch", required_argument, 0, O_PATCH},   CLI_LONGOPT_MEMORY_LIMIT,
        {"strict-size", no_argument, 0, O_STRICT},  CLI_LONGOPT_OUTPUT,
        {"pyramid", no_argument, 0, O_PYRAMID},     CLI_LONGOPT_TO,
        CLI_LONGOPT_JSON,                           CLI_LONGOPT_QUIET,
        CLI_LONGOPT_THREADS,
        {"help", no_argument, 0, 'h'},              {0, 0, 0, 0}};
    cli_io io = {0};
    const char *cmd = "terrain";
    uint32_t u;
    uint64_t mem = CLI_MEMORY_LIMIT_DEFAULT;
    int c;
    a->gen.seed = 1;
    uint32_t threads;
    if (!cli_threads_default(cmd, &threads))
        return CLI_EXIT_USAGE;
    while ((c = getopt_long(argc, argv, "o:jqh", longopts, NULL)) != -1) {
        if (cli_io_option(&io, c, optarg))
            continue;
        switch (c) {
        case O_METHOD:
            if (geo_terrain_method_from_name(optarg, &a->gen.method))
                return cli_usage_error(cmd, "--method: %s", geo_last_error());
            break;
        case O_SIZE:
            if (!cli_parse_uint(cmd, "--size", optarg, 2, GEO_TERRAIN_MAX_SIZE, &a->gen.size))
                return CLI_EXIT_USAGE;
            break;
        case O_SEED:
            if (!cli_parse_uint(cmd, "--seed", optarg, 0, UINT32_MAX, &a->gen.seed))
                return CLI_EXIT_USAGE;
            break;
        case O_BETA:
            if (!cli_parse_float(cmd, "--beta", optarg, &a->gen.beta))
                return CLI_EXIT_USAGE;
            if (!(a->gen.beta > 0.0f && a->gen.beta <= 8.0f))
                return cli_usage_error(cmd, "--beta: expected a value in (0, 8], got '%s'", optarg);
            break;
        case O_ROUGH:
            if (!cli_parse_float(cmd, "--roughness", optarg, &a->gen.roughness))
                return CLI_EXIT_USAGE;
            if (!(a->gen.roughness > 0.0f && a->gen.roughness <= 2.0f))
                return cli_usage_error(cmd, "--roughness: expected a value in (0, 2], got '%s'", optarg);
            break;
        case O_FREQ:
            if (!cli_parse_float(cmd, "--frequency", optarg, &a->gen.frequency))
                return CLI_EXIT_USAGE;
            if (!(a->gen.frequency > 0.0f && a->gen.frequency <= 65536.0f))
                return cli_usage_error(cmd, "--frequency: expected a value in (0, 65536], got '%s'", optarg);
            break;
        case O_OCT:
            if (!cli_parse_uint(cmd, "--octaves", optarg, 1, 24, &a->gen.fbm.octaves))
                return CLI_EXIT_USAGE;
            break;
        case O_LAC:
            if (!cli_parse_float(cmd, "--lacunarity", optarg, &a->gen.fbm.lacunarity))
                return CLI_EXIT_USAGE;
            if (!(a->gen.fbm.lacunarity >= 1.0f && a->gen.fbm.lacunarity <= 16.0f))
                return cli_usage_error(cmd, "--lacunarity: expected a value in [1, 16], got '%s'", optarg);
            break;
        case O_GAIN:
            if (!cli_parse_float(cmd, "--gain", optarg, &a->gen.fbm.gain))
                return CLI_EXIT_USAGE;
            if (!(a->gen.fbm.gain > 0.0f && a->gen.fbm.gain <= 1.0f))
                return cli_usage_error(cmd, "--gain: expected a value in (0, 1], got '%s'", optarg);
            break;
        case O_TILE: a->gen.tile = true; break;
        case O_ERODE:
            if (strcmp(optarg, "thermal") && strcmp(optarg, "hydraulic"))
                return cli_usage_error(cmd, "--erode: expected thermal or hydraulic, got '%s'", optarg);
            a->erode = optarg;
            break;
        case O_ITER:
            if (!cli_parse_uint(cmd, "--iterations", optarg, 1, 100000000, &a->iterations))
                return CLI_EXIT_USAGE;
            break;
        case O_MESH: a->mesh = optarg; break;
        case O_HEIGHT:
            if (!cli_parse_float(cmd, "--height", optarg, &a->height))
                return CLI_EXIT_USAGE;
            a->have_height = true;
            break;
        case O_EYE:
            if (!cli_parse_vec3(cmd, "--lod-eye", optarg, a->eye))
                return CLI_EXIT_USAGE;
            a->lod = true;
            break;
        case O_LODERR:
            if (!cli_parse_float(cmd, "--lod-error", optarg, &a->lod_error))
                return CLI_EXIT_USAGE;
            if (!(a->lod_error > 0.0f))
                return cli_usage_error(cmd, "--lod-error: expected a positive number of pixels, got '%s'", optarg);
            break;
        case O_PATCH:
            if (!cli_parse_uint(cmd, "--patch", optarg, 3, 4097, &a->patch))
                return CLI_EXIT_USAGE;
            if ((a->patch - 1) & (a->patch - 2))
                return cli_usage_error(cmd, "--patch: expected 2^p + 1, got %u", a->patch);
            break;
        case CLI_OPT_MEMORY_LIMIT:
            if (!cli_parse_memory_limit(cmd, optarg, &mem))
                return CLI_EXIT_USAGE;
            break;
        case O_STRICT: a->gen.reject_bad_size = true; break;
        case O_PYRAMID: a->pyramid = true; break;
        case CLI_OPT_THREADS:
            if (!cli_parse_threads(cmd, optarg, &threads))
                return CLI_EXIT_USAGE;
            break;
        case 'h': usage(stdout); return -1;
        default: return cli_usage_error(cmd, "unknown option");
        }
    }
    (void)u;
    a->gen.threads = (uint16_t)threads; /* CLI_THREADS_MAX fits */
    a->output = io.output;
    a->mesh_to = io.to;
    a->json = io.json;
    a->quiet = io.quiet;
    a->gen.memory_limit = mem;
    if (optind != argc)
        return cli_usage_error(cmd, "unexpected argument '%s'", argv[optind]);
    if (!a->output && !a->mesh)
        return cli_usage_error(cmd, "nothing to write: give -o OUT and/or --mesh OUT");
    if ((a->lod || a->lod_error > 0.0f || a->patch) && !a->mesh)
        return cli_usage_error(cmd, "--lod-eye, --lod-error and --patch need --mesh");
    if (a->lod_error > 0.0f && !a->lod)
        return cli_usage_error(cmd, "--lod-error needs --lod-eye");
    if (a->iterations && !a->erode)
        return cli_usage_error(cmd, "--iterations needs --erode");
    if (a->pyramid && a->gen.method != GEO_TERRAIN_SQUARE_SQUARE)
        return cli_usage_error(cmd, "--pyramid needs --method square-square");
    if (a->pyramid && !a->output)
        return cli_usage_error(cmd, "--pyramid needs -o OUT (the levels go beside it)");
    if (a->gen.method == GEO_TERRAIN_DIAMOND_SQUARE || a->gen.method == GEO_TERRAIN_SQUARE_SQUARE) {
        const float max = a->gen.method == GEO_TERRAIN_DIAMOND_SQUARE ? 4.5f : 6.0f;
        const float beta = a->gen.beta != 0.0f ? a->gen.beta : 2.0f * a->gen.roughness + 2.0f;
        if ((a->gen.beta != 0.0f || a->gen.roughness != 0.0f) && !(beta >= 2.0f && beta <= max))
            return cli_usage_error(cmd, "%s: beta %g (--beta, or 2 * --roughness + 2) outside [2, %g]",
                                   geo_terrain_method_name(a->gen.method), (double)beta, (double)max);
    }
    /* The size the method will use, and the field it needs, are known now:
     * a size past the maximum or the memory limit is a bad option value
     * (exit 2 here), not a failure after the work has started. */
    uint32_t requested = a->gen.size ? a->gen.size
                         : (a->gen.method == GEO_TERRAIN_DIAMOND_SQUARE || a->gen.method == GEO_TERRAIN_MIDPOINT)
                             ? 257u
                             : 256u;
    uint32_t size = geo_terrain_valid_size(a->gen.method, requested);
    if (size != requested && a->gen.reject_bad_size)
        return cli_usage_error(cmd, "--size %u: %s needs another size (see --help) and --strict-size is given",
                               requested, geo_terrain_method_name(a->gen.method));
    if (size > GEO_TERRAIN_MAX_SIZE)
        return cli_usage_error(cmd, "--size %u: %s needs %u, over the largest size %u", requested,
                               geo_terrain_method_name(a->gen.method), size, GEO_TERRAIN_MAX_SIZE);
    uint64_t rows = a->gen.method == GEO_TERRAIN_MIDPOINT ? 1 : size;
    uint64_t bytes = (uint64_t)size * rows * sizeof(float) * (a->gen.method == GEO_TERRAIN_SQUARE_SQUARE ? 2 : 1);
    /* The field lives through the run; beside it, one stage at a time:
     * erosion's per-sample change, the spectral slope's FFT buffers, the
     * 16-bit (or float) heightmap image, the pyramid's levels, or the
     * normalised copy and the grid mesh for --mesh (the LOD mesh is at most
     * the grid; its own work is checked when it runs). */
    uint64_t samples = (uint64_t)size * rows, stage = 0, n = size & ~1u;
    /* FFTW's plans take scratch of their transform's size beside the buffers */
    uint64_t spectral = rows > 1 && size >= 16 ? 2 * (n * n * 4 + n * (n / 2 + 1) * 8) : 0;
    uint64_t fft = a->gen.method == GEO_TERRAIN_FFT ? samples * 8 : 0;
    uint64_t image = a->output ? samples * 4 : 0;
    uint64_t pyramid = a->pyramid ? (uint64_t)size * size * 4 / 3 * 4 : 0;
    uint64_t mesh = a->mesh && rows > 1 ? samples * sizeof(float) + geo_terrain_mesh_bytes(size, (uint32_t)rows) : 0;
    const uint64_t stages[] = {fft, a->erode ? samples * sizeof(float) : 0, spectral, image, pyramid, mesh};
    for (size_t k = 0; k < sizeof stages / sizeof stages[0]; k++)
        stage = stages[k] > stage ? stages[k] : stage;
    bytes += stage;
    /* the allocator's rounding, and the libraries' own state (FFTW's plans,
     * libpng's and zlib's buffers): measured under 3% and 4 MiB */
    bytes += bytes / 32 + (4u << 20);
    if (geo_check_memory(bytes, mem, "needs a %ux%llu field%s", size, (unsigned long long)rows,
                         mesh && stage == mesh ? " and its grid mesh" : ""))
        return cli_usage_error(cmd, "--size %u %s", size, geo_last_error());
    if (a->lod && a->gen.method != GEO_TERRAIN_MIDPOINT) {
        /* the rule lod_field applies to the generated field, known now */
        uint32_t p = (a->patch ? a->patch : 33) - 1;
        if ((size - 1) % p != 0 && !(is_periodic(a) && size % p == 0))
            return cli_usage_error(cmd, "--lod-eye: the LOD mesh needs a size of k*%u + 1 (e.g. 2^n + 1), got %u", p,
                                   size);
    }
    if (a->gen.method == GEO_TERRAIN_MIDPOINT && (a->mesh || a->erode))
        return cli_usage_error(cmd, "midpoint makes a 1D profile: no --mesh or --erode");
    if (a->output && geo_image_format_from_path(a->output) == GEO_IMAGE_AUTO)
        return cli_usage_error(cmd, "%s: unknown heightmap format (use .png, .pgm, .pfm, .r16, .r32)", a->output);
    return CLI_EXIT_OK;
}

/* OUT.ext -> OUT_k.ext */
static bool level_path(char *buf, size_t size, const char *output, uint32_t k)
{
    const char *dot = strrchr(output, '.');
    int len = snprintf(buf, size, "%.*s_%u%s", (int)(dot - output), output, k, dot);
    return len > 0 && (size_t)len < size;
}

/* Every level of the square-square pyramid (the generator's, before any
 * erosion), each normalised to its own range like the main output. A
 * failure removes the levels already written. */
static int write_pyramid(const terrain_args *a, uint32_t size, cli_json *j)
{
    const float beta = a->gen.beta != 0.0f ? a->gen.beta
                       : a->gen.roughness != 0.0f ? 2.0f * a->gen.roughness + 2.0f
                                                  : 0.0f;
    geo_terrain_pyramid *py;
    geo_status s = geo_terrain_square_square_pyramid(NULL, size, beta, a->gen.seed, a->gen.memory_limit, &py);
    if (s)
        return cli_fail("terrain", s);
    char path[4096];
    int rc = CLI_EXIT_OK;
    uint32_t written = 0;
    for (uint32_t k = 0; k < py->levels && !rc; k++) {
        if (!level_path(path, sizeof path, a->output, k)) {
            rc = cli_usage_error("terrain", "%s: path too long for the pyramid levels", a->output);
            break;
        }
        geo_heightfield_summary sum;
        geo_heightfield_summarize(py->level[k], &sum);
        rc = write_heightmap(path, py->level[k], &sum);
        if (!rc)
            written++;
    }
    if (rc) {
        for (uint32_t k = 0; k < written; k++)
            if (level_path(path, sizeof path, a->output, k))
                remove(path);
        geo_terrain_pyramid_destroy(py);
        return rc;
    }
    if (j) {
        cli_json_array_begin(j, "pyramid");
        for (uint32_t k = 0; k < py->levels; k++) {
            geo_heightfield_summary sum;
            geo_heightfield_summarize(py->level[k], &sum);
            level_path(path, sizeof path, a->output, k);
            cli_json_object_begin(j, NULL);
            cli_json_int(j, "level", k);
            cli_json_int(j, "size", py->level[k]->width);
            cli_json_string(j, "file", path);
            cli_json_number(j, "min", sum.min);
            cli_json_number(j, "max", sum.max);
            cli_json_number(j, "mean", sum.mean);
            cli_json_object_end(j);
        }
        cli_json_array_end(j);
    }
    if (!a->quiet && !a->json) {
        char first[4096];
        level_path(first, sizeof first, a->output, 0);
        level_path(path, sizeof path, a->output, py->levels - 1);
        fprintf(stderr, "geo terrain: square-square pyramid, %u levels (1x1 .. %ux%u) -> %s .. %s\n", py->levels,
                size, size, first, path);
    }
    geo_terrain_pyramid_destroy(py);
    return CLI_EXIT_OK;
}

static int run_terrain(const terrain_args *a)
{
    double t0 = geo_wall_seconds();
    geo_heightfield *f;
    geo_terrain_stats st;
    geo_status s = geo_terrain_generate(&a->gen, &f, &st);
    if (s)
        return cli_fail("terrain", s);
    if (st.size_rounded && !a->quiet)
        fprintf(stderr, "geo terrain: warning: %s\n", st.warning);
    if (a->erode && !strcmp(a->erode, "thermal")) {
        geo_thermal_options o = {a->iterations, 0.0f, 0.0f};
        /* The default talus is relative to a 0..1 range. */
        geo_heightfield_normalize(f, 0.0f, 1.0f);
        s = geo_terrain_erode_thermal(f, &o);
    } else if (a->erode) {
        geo_hydraulic_options o;
        memset(&o, 0, sizeof o);
        o.droplets = a->iterations;
        o.seed = a->gen.seed;
        geo_heightfield_normalize(f, 0.0f, 1.0f);
        s = geo_terrain_erode_hydraulic(f, &o);
    }
    if (s) {
        geo_heightfield_destroy(f);
        return cli_fail("terrain", s);
    }
    double seconds = geo_wall_seconds() - t0;
    geo_heightfield_summary sum;
    geo_heightfield_summarize(f, &sum);
    double beta = NAN;
    if (f->height > 1 && f->width == f->height && f->width >= 16) {
        uint32_t n = f->width & ~1u; /* 2^n + 1 fields: the periodic (or windowed) 2^n block */
        bool window = !is_periodic(a);
        if (geo_heightfield_spectral_slope(f, n, window, &beta) != GEO_OK)
            beta = NAN;
    }
    int rc = CLI_EXIT_OK;
    if (a->output)
        rc = write_heightmap(a->output, f, &sum);
    cli_json j;
    if (a->json) {
        cli_json_begin(&j, stdout);
        cli_json_string(&j, "method", geo_terrain_method_name(a->gen.method));
        cli_json_int(&j, "size", f->width);
        cli_json_int(&j, "height_samples", f->height);
        cli_json_int(&j, "requested_size", st.requested_size);
        cli_json_bool(&j, "size_rounded", st.size_rounded);
        cli_json_int(&j, "seed", a->gen.seed);
        cli_json_number(&j, "min", sum.min);
        cli_json_number(&j, "max", sum.max);
        cli_json_number(&j, "mean", sum.mean);
        cli_json_number(&j, "beta_measured", beta);
        cli_json_number(&j, "seconds", seconds);
        if (a->output)
            cli_json_string(&j, "output", a->output);
    }
    if (!rc && a->pyramid)
        rc = write_pyramid(a, f->width, a->json ? &j : NULL);
    if (!rc && a->mesh)
        rc = write_mesh(a, f, &sum, a->json ? &j : NULL);
    if (a->json)
        cli_json_end(&j);
    if (!rc && !a->quiet && !a->json)
        fprintf(stderr, "geo terrain: %s %ux%u, heights %g..%g (mean %g), beta %.3f, %.3f s%s%s\n",
                geo_terrain_method_name(a->gen.method), f->width, f->height, (double)sum.min, (double)sum.max,
                sum.mean, beta, seconds, a->output ? " -> " : "", a->output ? a->output : "");
    geo_heightfield_destroy(f);
    return rc;
}

static int run(int argc, char **argv)
{
    terrain_args a;
    memset(&a, 0, sizeof a);
    int rc = parse(argc, argv, &a);
    if (rc)
        return rc < 0 ? CLI_EXIT_OK : rc;
    return run_terrain(&a);
}

static int demo(const char *dir, FILE *log)
{
    char png[1024], obj[1024], full[1024];
    cli_path(png, sizeof png, dir, "terrain_fft.png");
    cli_path(obj, sizeof obj, dir, "terrain_fft_lod.obj");
    cli_path(full, sizeof full, dir, "terrain_fft_full.obj");
    terrain_args a;
    memset(&a, 0, sizeof a);
    a.gen.method = GEO_TERRAIN_FFT;
    a.gen.size = 256;
    a.gen.seed = 7;
    a.gen.beta = 2.4f;
    a.output = png;
    a.mesh = obj;
    a.lod = true;
    a.eye[0] = 40.0f;
    a.eye[1] = 60.0f;
    a.eye[2] = 40.0f;
    a.lod_error = 1.0f;
    a.patch = 17;
    a.quiet = true;
    int rc = run_terrain(&a);
    if (rc)
        return rc;
    a.output = NULL;
    a.mesh = full;
    a.lod = false;
    a.lod_error = 0.0f;
    rc = run_terrain(&a);
    if (rc)
        return rc;
    fprintf(log, "  %s: FFT 1/f^2.4 terrain, 256x256, 16-bit heightmap\n", png);
    fprintf(log, "  %s: its geomipmapped LOD mesh for an eye at (40, 60, 40), 1 px error, crack-free\n", obj);
    fprintf(log, "  %s: the same terrain as a full-resolution grid, for comparison\n", full);
    return CLI_EXIT_OK;
}

const geo_cli_command geo_cli_cmd_terrain = {"terrain", "generate heightmaps (FFT, diamond-square, noise), LOD meshes",
                                             run, demo};
