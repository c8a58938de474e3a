/* PNG textures through libpng, from memory, expanded to RGBA8 (book §10.2).
 *
 * libpng reports errors by longjmp from its error callback. Everything the
 * decoder changes after setjmp lives in a context the caller owns (not in
 * automatic variables of the function that called setjmp, whose values a
 * longjmp would leave indeterminate), so the cleanup after an error sees
 * the real state: the image, once allocated, is freed and never returned. */
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "geo/image.h"
#include "internal/error.h"
#include "internal/memory_limit.h"

#if defined(GEO_HAVE_PNG)
#include <png.h>

typedef struct png_reader {
    const unsigned char *data;
    size_t size, pos;
    const char *name;
    const geo_image_decode_options *options;
    geo_image *image;      /* allocated once the header is checked */
    geo_status status;     /* set before png_error when the failure is ours */
    char message[256];
    char warning[128];     /* the first warning, which often says why an error followed */
    geo_image_info info;
} png_reader;

static void read_bytes(png_structp png, png_bytep out, size_t count)
{
    png_reader *r = png_get_io_ptr(png);
    if (count > r->size - r->pos)
        png_error(png, "truncated data");
    memcpy(out, r->data + r->pos, count);
    r->pos += count;
}

static void on_error(png_structp png, png_const_charp message)
{
    png_reader *r = png_get_error_ptr(png);
    if (!r->message[0])
        snprintf(r->message, sizeof r->message, "%s", message);
    png_longjmp(png, 1);
}

/* Warnings (a bad CRC in an ancillary chunk, an unknown sRGB intent) leave a
 * usable image; the library never prints. */
static void on_warning(png_structp png, png_const_charp message)
{
    png_reader *r = png_get_error_ptr(png);
    if (!r->warning[0])
        snprintf(r->warning, sizeof r->warning, "%s", message);
}

/* Whether the file's texels are sRGB-encoded: everything but a declared
 * linear gamma (gAMA 1.0 with no sRGB or colour profile chunk). */
static bool is_srgb(png_structp png, png_infop info)
{
    if (png_get_valid(png, info, PNG_INFO_sRGB) || png_get_valid(png, info, PNG_INFO_iCCP))
        return true;
    png_fixed_point gamma;
    if (png_get_gAMA_fixed(png, info, &gamma))
        return !(gamma > 90000 && gamma < 110000); /* gAMA stores 1/gamma * 100000 */
    return true;
}

/* The decode proper; returns 0, or 1 after an error (r->message says which). */
static int decode(png_reader *r, png_structp png, png_infop info)
{
    if (setjmp(png_jmpbuf(png)))
        return 1;
    png_set_read_fn(png, r, read_bytes);
    /* Ancillary chunks (text, profiles) are small; libpng's own cap on one
     * chunk's allocation keeps a forged length from costing gigabytes. */
    png_set_chunk_malloc_max(png, 8u << 20);
    png_read_info(png, info);
    png_uint_32 w = 0, h = 0;
    int depth = 0, color = 0, interlace = 0;
    png_get_IHDR(png, info, &w, &h, &depth, &color, &interlace, NULL, NULL);
    r->info.codec = GEO_IMAGE_CODEC_PNG;
    r->info.width = w;
    r->info.height = h;
    r->info.bit_depth = (uint32_t)depth;
    r->info.palette = color == PNG_COLOR_TYPE_PALETTE;
    bool trns = png_get_valid(png, info, PNG_INFO_tRNS) != 0;
    r->info.channels = color == PNG_COLOR_TYPE_GRAY ? 1u + trns
                       : color == PNG_COLOR_TYPE_GRAY_ALPHA ? 2u
                       : color == PNG_COLOR_TYPE_RGB || color == PNG_COLOR_TYPE_PALETTE ? 3u + trns
                                                                                       : 4u;
    r->info.srgb = is_srgb(png, info);
    if (w < 1 || h < 1 || w > 65535 || h > 65535) {
        r->status = GEO_ERR_LIMIT;
        snprintf(r->message, sizeof r->message, "declared size %ux%u outside 1..65535", (unsigned)w, (unsigned)h);
        png_error(png, r->message);
    }
    /* The texels, checked against the limit before anything is allocated. */
    if (geo_check_memory(geo_sat_mul((uint64_t)w * h, 4), r->options ? r->options->memory_limit : 0,
                         "%s: %ux%u RGBA texels", r->name, (unsigned)w, (unsigned)h)) {
        r->status = GEO_ERR_LIMIT;
        snprintf(r->message, sizeof r->message, "%s", geo_last_error());
        png_error(png, r->message);
    }
    /* Every colour type and depth to 8-bit RGBA: palettes and low-depth grey
     * expanded, tRNS to alpha, 16 bits scaled with rounding, grey to RGB, an
     * opaque alpha where the file has none. */
    png_set_expand(png);
    png_set_scale_16(png);
    png_set_gray_to_rgb(png);
    png_set_add_alpha(png, 0xFF, PNG_FILLER_AFTER);
    int passes = png_set_interlace_handling(png);
    png_read_update_info(png, info);
    if (png_get_rowbytes(png, info) != (size_t)w * 4) {
        r->status = GEO_ERR_INVALID_DATA;
        png_error(png, "unexpected row layout after conversion to RGBA");
    }
    geo_image *im;
    geo_status s = geo_image_create(r->options ? r->options->allocator : NULL, w, h, 4, GEO_PIXEL_U8,
                                    r->options ? r->options->memory_limit : 0, &im);
    if (s) {
        r->status = s;
        snprintf(r->message, sizeof r->message, "%s", geo_last_error());
        png_error(png, r->message);
    }
    r->image = im;
    for (int p = 0; p < passes; p++)
        for (png_uint_32 y = 0; y < h; y++)
            png_read_row(png, geo_image_row(r->image, y), NULL);
    return 0;
}

geo_status geo_image_decode_png(const void *data, size_t size, const char *name,
                                const geo_image_decode_options *options, geo_image **out, geo_image_info *info)
{
    *out = NULL;
    if (!name)
        name = "image";
    if (size < 8 || png_sig_cmp(data, 0, 8) != 0)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: not a PNG file (no PNG signature)", name);
    png_reader r;
    memset(&r, 0, sizeof r);
    r.data = data;
    r.size = size;
    r.name = name;
    r.options = options;
    r.status = GEO_OK;
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &r, on_error, on_warning);
    png_infop pinfo = png ? png_create_info_struct(png) : NULL;
    if (!png || !pinfo) {
        png_destroy_read_struct(&png, &pinfo, NULL);
        return geo_fail_oom();
    }
    int failed = decode(&r, png, pinfo);
    png_destroy_read_struct(&png, &pinfo, NULL);
    if (failed) {
        geo_image_destroy(r.image);
        if (r.status == GEO_ERR_LIMIT && strstr(r.message, name) == r.message)
            return geo_fail(GEO_ERR_LIMIT, "%s", r.message);
        return geo_fail(r.status ? r.status : GEO_ERR_INVALID_DATA, "%s: PNG: %s%s%s%s", name, r.message,
                        r.warning[0] ? " (" : "", r.warning, r.warning[0] ? ")" : "");
    }
    if (info)
        *info = r.info;
    *out = r.image;
    return GEO_OK;
}

#else

geo_status geo_image_decode_png(const void *data, size_t size, const char *name,
                                const geo_image_decode_options *options, geo_image **out, geo_image_info *info)
{
    (void)data;
    (void)size;
    (void)options;
    (void)info;
    *out = NULL;
    return geo_fail(GEO_ERR_UNSUPPORTED, "%s: this build decodes no PNG (libpng-dev was not found)",
                    name ? name : "image");
}

#endif
