/* geo demo [-o DIR]: the main job — every subcommand that has a demo writes
 * its examples into DIR, from built-in defaults, and says what it made. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "cli.h"
#include "demo_inputs.h"
#include "geo/io.h"
#include "geo/mesh.h"
#include "geo/raster.h"
#ifdef GEO_HAVE_RENDER
#include "render.h"
#endif

static void usage(FILE *out)
{
    fprintf(out, "Usage: geo demo [-o DIR]\n\n"
                 "Writes a gallery of generated and processed models into DIR (default: geo-demo)\n"
                 "and prints what each file shows and where its input came from; then renders every\n"
                 "model into DIR/gallery.png, a contact sheet with the file names (when a GL backend\n"
                 "can start). Inputs come from the project's data/ (found from the executable: a\n"
                 "build tree's data/ or the installed share/libgeo), the Debian data packages\n"
                 "scripts/setup installs (libcgal-demo's data.tar.gz, or the copy CGAL_DATA_TAR\n"
                 "names), else ../shared/data (GEO_SHARED_DATA). An input found nowhere is reported\n"
                 "as MISSING and its outputs are not written; the rest still are, and the exit\n"
                 "status is 3.\n");
}


#ifdef GEO_HAVE_RENDER

/* ---- the gallery: every model the examples wrote, on one contact sheet ---- */

enum { TILE = 160, GAP = 4, LABEL = 12, GLYPH_W = 5, GLYPH_H = 7 };

/* A 5x7 bitmap font (rows top-down, bit 4 the leftmost column) for the
 * characters file names use; anything else prints as a blank. */
static const char glyph_chars[] = "abcdefghijklmnopqrstuvwxyz0123456789_-.";
static const unsigned char glyphs[][GLYPH_H] = {
    {0x00, 0x0e, 0x01, 0x0f, 0x11, 0x13, 0x0d}, {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1e}, /* a b */
    {0x00, 0x0e, 0x10, 0x10, 0x10, 0x11, 0x0e}, {0x01, 0x01, 0x0d, 0x13, 0x11, 0x11, 0x0f}, /* c d */
    {0x00, 0x0e, 0x11, 0x1f, 0x10, 0x10, 0x0e}, {0x06, 0x09, 0x08, 0x1c, 0x08, 0x08, 0x08}, /* e f */
    {0x00, 0x0f, 0x11, 0x11, 0x0f, 0x01, 0x0e}, {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11}, /* g h */
    {0x04, 0x00, 0x0c, 0x04, 0x04, 0x04, 0x0e}, {0x02, 0x00, 0x06, 0x02, 0x02, 0x12, 0x0c}, /* i j */
    {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12}, {0x0c, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0e}, /* k l */
    {0x00, 0x1a, 0x15, 0x15, 0x15, 0x11, 0x11}, {0x00, 0x16, 0x19, 0x11, 0x11, 0x11, 0x11}, /* m n */
    {0x00, 0x0e, 0x11, 0x11, 0x11, 0x11, 0x0e}, {0x00, 0x1e, 0x11, 0x11, 0x1e, 0x10, 0x10}, /* o p */
    {0x00, 0x0f, 0x11, 0x11, 0x0f, 0x01, 0x01}, {0x00, 0x16, 0x19, 0x10, 0x10, 0x10, 0x10}, /* q r */
    {0x00, 0x0f, 0x10, 0x0e, 0x01, 0x01, 0x1e}, {0x08, 0x08, 0x1c, 0x08, 0x08, 0x09, 0x06}, /* s t */
    {0x00, 0x11, 0x11, 0x11, 0x11, 0x13, 0x0d}, {0x00, 0x11, 0x11, 0x11, 0x11, 0x0a, 0x04}, /* u v */
    {0x00, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0a}, {0x00, 0x11, 0x0a, 0x04, 0x04, 0x0a, 0x11}, /* w x */
    {0x00, 0x11, 0x11, 0x11, 0x0f, 0x01, 0x0e}, {0x00, 0x1f, 0x02, 0x04, 0x08, 0x10, 0x1f}, /* y z */
    {0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e}, {0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e}, /* 0 1 */
    {0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f}, {0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e}, /* 2 3 */
    {0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02}, {0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e}, /* 4 5 */
    {0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e}, {0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}, /* 6 7 */
    {0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e}, {0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c}, /* 8 9 */
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1f}, {0x00, 0x00, 0x00, 0x1f, 0x00, 0x00, 0x00}, /* _ - */
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x0c},                                             /* . */
};

/* Writes `text` at (x, y) in light grey, clipped to `max_width` pixels. */
static void draw_label(geo_image *img, uint32_t x, uint32_t y, const char *text, uint32_t max_width)
{
    for (size_t i = 0; text[i] && (i + 1) * (GLYPH_W + 1) <= max_width; i++) {
        char c = text[i] >= 'A' && text[i] <= 'Z' ? (char)(text[i] - 'A' + 'a') : text[i];
        const char *at = strchr(glyph_chars, c);
        if (!at || !c)
            continue;
        const unsigned char *g = glyphs[at - glyph_chars];
        for (uint32_t row = 0; row < GLYPH_H; row++)
            for (uint32_t col = 0; col < GLYPH_W; col++)
                if (g[row] & (0x10u >> col)) {
                    unsigned char *p = (unsigned char *)geo_image_row(img, y + row) +
                                       3 * (x + (uint32_t)i * (GLYPH_W + 1) + col);
                    p[0] = p[1] = p[2] = 225;
                }
    }
}

static bool is_model(const char *name)
{
    const char *dot = strrchr(name, '.');
    if (!dot)
        return false;
    static const char *const exts[] = {".obj", ".off", ".ply", ".stl"};
    for (size_t i = 0; i < sizeof exts / sizeof exts[0]; i++)
        if (strcasecmp(dot, exts[i]) == 0)
            return true;
    return false;
}

static int compare_names(const void *a, const void *b) { return strcmp(*(char *const *)a, *(char *const *)b); }

/* Renders every model file in `dir` (those with faces) into one tile each
 * of a contact sheet, file names underneath, and writes DIR/gallery.png. */
static int write_gallery(const char *dir, FILE *log)
{
    DIR *d = opendir(dir);
    if (!d) {
        fprintf(stderr, "geo demo: %s: cannot list: %s\n", dir, strerror(errno));
        return CLI_EXIT_IO;
    }
    char **names = NULL;
    size_t count = 0, capacity = 0;
    int rc = CLI_EXIT_OK;
    for (struct dirent *e; (e = readdir(d));) {
        if (e->d_name[0] == '.' || !is_model(e->d_name))
            continue;
        if (count == capacity) {
            capacity = capacity ? 2 * capacity : 32;
            char **grown = realloc(names, capacity * sizeof *names);
            if (!grown) {
                rc = CLI_EXIT_DATA;
                break;
            }
            names = grown;
        }
        if (!(names[count] = strdup(e->d_name))) {
            rc = CLI_EXIT_DATA;
            break;
        }
        count++;
    }
    closedir(d);
    if (rc || count == 0) {
        for (size_t i = 0; i < count; i++)
            free(names[i]);
        free(names);
        if (rc)
            fprintf(stderr, "geo demo: out of memory listing %s\n", dir);
        return rc;
    }
    qsort(names, count, sizeof *names, compare_names);

    geo_render_context *ctx = NULL;
    geo_renderer *renderer = NULL;
    geo_image *sheet = NULL;
    geo_status st = geo_render_context_create(GEO_RENDER_BACKEND_AUTO, TILE, TILE, 4, 0, &ctx);
    if (!st)
        st = geo_renderer_create(geo_render_context_gl(ctx), &renderer);
    if (st) {
        fprintf(log, "gallery: skipped, %s\n", geo_last_error());
        goto done;
    }
    uint32_t columns = 1;
    while (columns * columns < count)
        columns++;
    uint32_t rows = (uint32_t)((count + columns - 1) / columns);
    uint32_t cell_h = TILE + LABEL;
    st = geo_image_create(NULL, GAP + columns * (TILE + GAP), GAP + rows * (cell_h + GAP), 3, GEO_PIXEL_U8, 0, &sheet);
    if (st)
        goto done;
    for (uint32_t y = 0; y < sheet->height; y++)
        memset(geo_image_row(sheet, y), 40, (size_t)sheet->width * 3);
    uint32_t drawn = 0;
    for (size_t i = 0; i < count; i++) {
        char path[4096];
        cli_path(path, sizeof path, dir, names[i]);
        geo_mesh *mesh = NULL;
        if (geo_mesh_read(path, NULL, &mesh, NULL) != GEO_OK || mesh->face_count == 0) {
            geo_mesh_destroy(mesh); /* lines-only files (curves, L-systems) have nothing to shade */
            continue;
        }
        geo_render_context_bind(ctx);
        st = geo_renderer_upload(renderer, mesh);
        geo_mesh_destroy(mesh);
        geo_image *tile = NULL;
        if (!st) {
            geo_render_options o = geo_render_options_default();
            st = geo_renderer_draw(renderer, &o, TILE, TILE);
        }
        if (!st)
            st = geo_render_context_read(ctx, &tile);
        if (st)
            goto done;
        uint32_t x0 = GAP + (drawn % columns) * (TILE + GAP), y0 = GAP + (drawn / columns) * (cell_h + GAP);
        for (uint32_t y = 0; y < TILE; y++)
            memcpy((unsigned char *)geo_image_row(sheet, y0 + y) + 3 * x0, geo_image_row(tile, y), (size_t)TILE * 3);
        geo_image_destroy(tile);
        draw_label(sheet, x0 + 2, y0 + TILE + (LABEL - GLYPH_H) / 2, names[i], TILE - 2);
        drawn++;
    }
    if (drawn == 0)
        goto done;
    if (drawn < count) { /* crop the rows the skipped files left empty */
        uint32_t used_rows = (drawn + columns - 1) / columns;
        sheet->height = GAP + used_rows * (cell_h + GAP);
    }
    char out[4096];
    cli_path(out, sizeof out, dir, "gallery.png");
    st = geo_image_write(out, sheet, GEO_IMAGE_PNG);
    if (!st)
        fprintf(log, "%s: contact sheet of the %u models above (%ux%u tiles, names underneath)\n", out, drawn, TILE,
                TILE);
done:
    if (st)
        rc = cli_fail("demo", st);
    geo_image_destroy(sheet);
    if (renderer) {
        geo_render_context_bind(ctx);
        geo_renderer_destroy(renderer);
    }
    geo_render_context_destroy(ctx);
    for (size_t i = 0; i < count; i++)
        free(names[i]);
    free(names);
    return rc;
}

#endif

static int run(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"output", required_argument, 0, 'o'}, {"help", no_argument, 0, 'h'}, {0, 0, 0, 0}};
    const char *dir = "geo-demo";
    int c;
    while ((c = getopt_long(argc, argv, "o:h", longopts, NULL)) != -1) {
        switch (c) {
        case 'o': dir = optarg; break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("demo", "unknown option");
        }
    }
    if (optind != argc)
        return cli_usage_error("demo", "unexpected argument '%s'", argv[optind]);
    if (mkdir(dir, 0755) != 0 && errno != EEXIST) {
        fprintf(stderr, "geo demo: %s: cannot create directory: %s\n", dir, strerror(errno));
        return CLI_EXIT_IO;
    }
    size_t count;
    const geo_cli_command *const *commands = cli_commands(&count);
    int worst = CLI_EXIT_OK, ran = 0, incomplete = 0;
    printf("geo demo: writing into %s/\n", dir);
    for (size_t i = 0; i < count; i++) {
        if (!commands[i]->demo)
            continue;
        double t0 = geo_wall_seconds();
        int rc = commands[i]->demo(dir, stdout);
        double ms = (geo_wall_seconds() - t0) * 1e3;
        if (rc == CLI_DEMO_MISSING_INPUT) {
            fprintf(stderr, "geo demo: %s example incomplete: an input is missing (see above)\n", commands[i]->name);
            incomplete++;
        } else if (rc) {
            fprintf(stderr, "geo demo: %s example failed (exit %d)\n", commands[i]->name, rc);
        } else {
            /* timings on stderr: stdout lists what was made, the same on every run */
            fprintf(stderr, "  (%s: %.0f ms)\n", commands[i]->name, ms);
        }
        if (rc && (!worst || worst == CLI_DEMO_MISSING_INPUT))
            worst = rc;
        ran++;
    }
#ifdef GEO_HAVE_RENDER
    int gallery = write_gallery(dir, stdout);
    if (gallery)
        worst = gallery;
#endif
    if (incomplete)
        printf("geo demo: %d example sets, %d of them INCOMPLETE for want of an input (see stderr)\n", ran,
               incomplete);
    else
        printf("geo demo: %d example sets %s\n", ran, worst ? "with failures" : "done");
    return worst;
}

const geo_cli_command geo_cli_cmd_demo = {"demo", "write a gallery of examples into a folder (the main job)",
                                          run, NULL};
