/* JPEG textures through libjpeg-turbo, from memory, to RGBA8 (book §10.2).
 *
 * libjpeg's default error manager prints and exits; this one records the
 * message and longjmps back, and its warnings print nothing. A truncated
 * file is an error, not a warning: libjpeg would pad the missing scanlines
 * with grey and report success, handing out texels the file never had.
 * As in image_png.c, all state changed after setjmp lives in a context the
 * caller owns, so the cleanup after a longjmp sees its real values. */
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "geo/image.h"
#include "internal/error.h"
#include "internal/memory_limit.h"

#if defined(GEO_HAVE_JPEG)
#include <limits.h>
#include <setjmp.h>
/* jpeglib.h needs size_t and FILE declared first (stdio.h above). */
#include <jpeglib.h>
#include <jerror.h>

typedef struct jpeg_reader {
    struct jpeg_error_mgr manager; /* first, so the error callbacks find the reader */
    jmp_buf jump;
    geo_status status;
    bool truncated;
    char message[JMSG_LENGTH_MAX + 64];
    geo_image *image;
    geo_image_info info;
} jpeg_reader;

static void on_error_exit(j_common_ptr cinfo)
{
    jpeg_reader *r = (jpeg_reader *)cinfo->err;
    if (!r->message[0])
        cinfo->err->format_message(cinfo, r->message);
    longjmp(r->jump, 1);
}

/* Warnings (level -1) and trace messages: nothing is printed. Premature end
 * of data is remembered, to fail the decode once it returns. */
static void on_message(j_common_ptr cinfo, int level)
{
    jpeg_reader *r = (jpeg_reader *)cinfo->err;
    if (level < 0) {
        if (cinfo->err->msg_code == JWRN_JPEG_EOF)
            r->truncated = true;
        cinfo->err->num_warnings++;
    }
}

static void on_output(j_common_ptr cinfo) { (void)cinfo; }

static int decode(jpeg_reader *r, struct jpeg_decompress_struct *cinfo, const unsigned char *data, size_t size,
                  const char *name, const geo_image_decode_options *options)
{
    if (setjmp(r->jump))
        return 1;
    jpeg_create_decompress(cinfo);
    uint64_t limit = geo_memory_limit_or_default(options ? options->memory_limit : 0);
    /* libjpeg's own working memory (a progressive file's coefficients) within the same limit */
    cinfo->mem->max_memory_to_use = limit > (uint64_t)LONG_MAX ? LONG_MAX : (long)limit;
    jpeg_mem_src(cinfo, data, (unsigned long)size);
    jpeg_read_header(cinfo, TRUE);
    uint32_t w = cinfo->image_width, h = cinfo->image_height;
    r->info.codec = GEO_IMAGE_CODEC_JPEG;
    r->info.width = w;
    r->info.height = h;
    r->info.channels = (uint32_t)cinfo->num_components;
    r->info.bit_depth = (uint32_t)cinfo->data_precision;
    r->info.srgb = true; /* JFIF is sRGB-encoded YCbCr */
    if (w < 1 || h < 1 || w > 65535 || h > 65535) {
        r->status = GEO_ERR_LIMIT;
        snprintf(r->message, sizeof r->message, "declared size %ux%u outside 1..65535", w, h);
        return 1;
    }
    if (geo_check_memory(geo_sat_mul((uint64_t)w * h, 4), limit, "%s: %ux%u RGBA texels", name, w, h)) {
        r->status = GEO_ERR_LIMIT;
        snprintf(r->message, sizeof r->message, "%s", geo_last_error());
        return 1;
    }
    switch (cinfo->jpeg_color_space) {
    case JCS_GRAYSCALE:
    case JCS_YCbCr:
    case JCS_RGB: break;
    default:
        r->status = GEO_ERR_UNSUPPORTED;
        snprintf(r->message, sizeof r->message, "colour space %d (CMYK / YCCK) is not supported",
                 (int)cinfo->jpeg_color_space);
        return 1;
    }
    cinfo->out_color_space = JCS_EXT_RGBA; /* grey and YCbCr straight to RGBA, alpha 255 */
    jpeg_start_decompress(cinfo);
    if (cinfo->output_width != w || cinfo->output_height != h || cinfo->output_components != 4) {
        r->status = GEO_ERR_INVALID_DATA;
        snprintf(r->message, sizeof r->message, "unexpected output layout");
        return 1;
    }
    geo_image *im;
    geo_status s = geo_image_create(options ? options->allocator : NULL, w, h, 4, GEO_PIXEL_U8,
                                    options ? options->memory_limit : 0, &im);
    if (s) {
        r->status = s;
        snprintf(r->message, sizeof r->message, "%s", geo_last_error());
        return 1;
    }
    r->image = im;
    while (cinfo->output_scanline < h && !r->truncated) {
        JSAMPROW row = geo_image_row(r->image, cinfo->output_scanline);
        jpeg_read_scanlines(cinfo, &row, 1);
    }
    if (r->truncated) {
        snprintf(r->message, sizeof r->message, "truncated data (premature end at scanline %u of %u)",
                 (unsigned)cinfo->output_scanline, h);
        return 1;
    }
    /* The end of a progressive file's last scan: truncation there leaves
     * later refinements missing. */
    jpeg_finish_decompress(cinfo);
    if (r->truncated) {
        snprintf(r->message, sizeof r->message, "truncated data (premature end of file)");
        return 1;
    }
    return 0;
}

geo_status geo_image_decode_jpeg(const void *data, size_t size, const char *name,
                                 const geo_image_decode_options *options, geo_image **out, geo_image_info *info)
{
    *out = NULL;
    if (!name)
        name = "image";
    const unsigned char *b = data;
    if (size < 3 || b[0] != 0xFF || b[1] != 0xD8 || b[2] != 0xFF)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: not a JPEG file (no SOI marker)", name);
    jpeg_reader r;
    memset(&r, 0, sizeof r);
    struct jpeg_decompress_struct cinfo;
    memset(&cinfo, 0, sizeof cinfo);
    cinfo.err = jpeg_std_error(&r.manager);
    r.manager.error_exit = on_error_exit;
    r.manager.emit_message = on_message;
    r.manager.output_message = on_output;
    int failed = decode(&r, &cinfo, data, size, name, options);
    jpeg_destroy_decompress(&cinfo);
    if (failed) {
        geo_image_destroy(r.image);
        if (r.status == GEO_ERR_LIMIT && strstr(r.message, name) == r.message)
            return geo_fail(GEO_ERR_LIMIT, "%s", r.message);
        return geo_fail(r.status ? r.status : GEO_ERR_INVALID_DATA, "%s: JPEG: %s", name, r.message);
    }
    if (info)
        *info = r.info;
    *out = r.image;
    return GEO_OK;
}

#else

geo_status geo_image_decode_jpeg(const void *data, size_t size, const char *name,
                                 const geo_image_decode_options *options, geo_image **out, geo_image_info *info)
{
    (void)data;
    (void)size;
    (void)options;
    (void)info;
    *out = NULL;
    return geo_fail(GEO_ERR_UNSUPPORTED, "%s: this build decodes no JPEG (libjpeg62-turbo-dev was not found)",
                    name ? name : "image");
}

#endif
