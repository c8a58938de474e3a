/* Image buffers and PNG / PGM / PPM / PFM / RAW files. */
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "geo/raster.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/output.h"

#if defined(GEO_HAVE_PNG)
#include <png.h>
#endif

size_t geo_pixel_type_size(geo_pixel_type type)
{
    return type == GEO_PIXEL_U8 ? 1 : type == GEO_PIXEL_U16 ? 2 : 4;
}

geo_status geo_image_create(const geo_allocator *allocator, uint32_t width, uint32_t height, uint32_t channels,
                            geo_pixel_type type, uint64_t memory_limit, geo_image **out)
{
    *out = NULL;
    if (width < 1 || height < 1 || width > 65535 || height > 65535)
        return geo_fail(GEO_ERR_LIMIT, "image: size %ux%u outside 1..65535", width, height);
    if (channels < 1 || channels > 4 || (unsigned)type > GEO_PIXEL_F32)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "image: %u channels or pixel type %d unsupported", channels,
                        (int)type);
    uint64_t stride = (uint64_t)width * channels * geo_pixel_type_size(type);
    uint64_t bytes = stride * height;
    geo_status s = geo_check_memory(bytes, memory_limit ? memory_limit : GEO_IMAGE_MEMORY_LIMIT_DEFAULT,
                                    "image: %ux%u with %u channels of %zu bytes", width, height, channels,
                                    geo_pixel_type_size(type));
    if (s)
        return s;
    geo_image *im = geo_alloc(allocator, sizeof *im);
    if (!im)
        return geo_fail_oom();
    im->data = geo_alloc(allocator, (size_t)bytes);
    if (!im->data) {
        geo_free(allocator, im, sizeof *im);
        return geo_fail_oom();
    }
    memset(im->data, 0, (size_t)bytes);
    im->width = width;
    im->height = height;
    im->channels = channels;
    im->type = type;
    im->stride = (size_t)stride;
    im->allocator = allocator;
    *out = im;
    return GEO_OK;
}

void geo_image_destroy(geo_image *im)
{
    if (!im)
        return;
    geo_free(im->allocator, im->data, im->stride * im->height);
    geo_free(im->allocator, im, sizeof *im);
}

geo_status geo_image_from_floats(const float *values, uint32_t width, uint32_t height, float lo, float hi,
                                 geo_pixel_type type, geo_image **out)
{
    geo_status s = geo_image_create(NULL, width, height, 1, type, 0, out);
    if (s)
        return s;
    geo_image *im = *out;
    double range = (double)hi - (double)lo;
    double top = type == GEO_PIXEL_U8 ? 255.0 : 65535.0;
    double scale = range > 0.0 ? top / range : 0.0;
    for (uint32_t y = 0; y < height; y++) {
        const float *src = values + (size_t)y * width;
        void *row = geo_image_row(im, y);
        for (uint32_t x = 0; x < width; x++) {
            if (type == GEO_PIXEL_F32) {
                ((float *)row)[x] = src[x];
                continue;
            }
            double v = ((double)src[x] - lo) * scale + 0.5;
            v = v < 0.0 ? 0.0 : v > top ? top : v; /* NaN lands on 0 */
            if (!(v >= 0.0))
                v = 0.0;
            if (type == GEO_PIXEL_U8)
                ((uint8_t *)row)[x] = (uint8_t)v;
            else
                ((uint16_t *)row)[x] = (uint16_t)v;
        }
    }
    return GEO_OK;
}

static const char *extension(const char *path)
{
    const char *slash = strrchr(path, '/'), *dot = strrchr(path, '.');
    return dot && (!slash || dot > slash) ? dot + 1 : "";
}

static bool ext_is(const char *ext, const char *name)
{
    for (; *ext && *name; ext++, name++)
        if (tolower((unsigned char)*ext) != *name)
            return false;
    return !*ext && !*name;
}

geo_image_format geo_image_format_from_path(const char *path)
{
    const char *e = extension(path);
    if (ext_is(e, "png"))
        return GEO_IMAGE_PNG;
    if (ext_is(e, "pgm") || ext_is(e, "ppm") || ext_is(e, "pnm"))
        return GEO_IMAGE_PNM;
    if (ext_is(e, "pfm"))
        return GEO_IMAGE_PFM;
    if (ext_is(e, "raw") || ext_is(e, "r8") || ext_is(e, "r16") || ext_is(e, "r32"))
        return GEO_IMAGE_RAW;
    return GEO_IMAGE_AUTO;
}

/* ---- writers ------------------------------------------------------------ */

static geo_status write_pnm(FILE *out, const geo_image *im, const char *path)
{
    if (im->type == GEO_PIXEL_F32 || (im->channels != 1 && im->channels != 3))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: PGM/PPM needs 8/16-bit samples with 1 or 3 channels", path);
    fprintf(out, "P%c\n%u %u\n%u\n", im->channels == 1 ? '5' : '6', im->width, im->height,
            im->type == GEO_PIXEL_U8 ? 255u : 65535u);
    size_t samples = (size_t)im->width * im->channels;
    uint8_t *buf = geo_alloc(im->allocator, samples * 2);
    if (!buf)
        return geo_fail_oom();
    for (uint32_t y = 0; y < im->height; y++) {
        const void *row = geo_image_row(im, y);
        if (im->type == GEO_PIXEL_U8) {
            fwrite(row, 1, samples, out);
            continue;
        }
        for (size_t i = 0; i < samples; i++) { /* PNM's 16-bit samples are big-endian */
            uint16_t v = ((const uint16_t *)row)[i];
            buf[2 * i] = (uint8_t)(v >> 8);
            buf[2 * i + 1] = (uint8_t)v;
        }
        fwrite(buf, 2, samples, out);
    }
    geo_free(im->allocator, buf, samples * 2);
    return GEO_OK;
}

static void put_le32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static geo_status write_samples_le(FILE *out, const geo_image *im, uint32_t y)
{
    size_t samples = (size_t)im->width * im->channels, size = geo_pixel_type_size(im->type);
    const void *row = geo_image_row(im, y);
    uint8_t *buf = geo_alloc(im->allocator, samples * size);
    if (!buf)
        return geo_fail_oom();
    for (size_t i = 0; i < samples; i++) {
        if (im->type == GEO_PIXEL_U8) {
            buf[i] = ((const uint8_t *)row)[i];
        } else if (im->type == GEO_PIXEL_U16) {
            uint16_t v = ((const uint16_t *)row)[i];
            buf[2 * i] = (uint8_t)v;
            buf[2 * i + 1] = (uint8_t)(v >> 8);
        } else {
            uint32_t bits;
            memcpy(&bits, (const float *)row + i, 4);
            put_le32(buf + 4 * i, bits);
        }
    }
    fwrite(buf, size, samples, out);
    geo_free(im->allocator, buf, samples * size);
    return GEO_OK;
}

static geo_status write_pfm(FILE *out, const geo_image *im, const char *path)
{
    if (im->type != GEO_PIXEL_F32 || (im->channels != 1 && im->channels != 3))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: PFM needs float samples with 1 or 3 channels", path);
    /* Negative scale = little-endian; PFM stores rows bottom to top. */
    fprintf(out, "P%c\n%u %u\n-1.0\n", im->channels == 1 ? 'f' : 'F', im->width, im->height);
    geo_status s = GEO_OK;
    for (uint32_t y = im->height; y-- > 0 && !s;)
        s = write_samples_le(out, im, y);
    return s;
}

static geo_status write_raw(FILE *out, const geo_image *im, const char *path)
{
    const char *e = extension(path);
    if ((ext_is(e, "r8") && im->type != GEO_PIXEL_U8) || (ext_is(e, "r16") && im->type != GEO_PIXEL_U16) ||
        (ext_is(e, "r32") && im->type != GEO_PIXEL_F32))
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: the extension does not match the %zu-byte samples", path,
                        geo_pixel_type_size(im->type));
    geo_status s = GEO_OK;
    for (uint32_t y = 0; y < im->height && !s; y++)
        s = write_samples_le(out, im, y);
    return s;
}

#if defined(GEO_HAVE_PNG)
static void png_error_fn(png_structp png, png_const_charp message)
{
    char *buf = png_get_error_ptr(png);
    snprintf(buf, 200, "%s", message);
    png_longjmp(png, 1);
}

static void png_warning_fn(png_structp png, png_const_charp message)
{
    (void)png;
    (void)message;
}

static geo_status write_png(FILE *out, const geo_image *im, const char *path)
{
    if (im->type == GEO_PIXEL_F32)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: PNG needs 8 or 16-bit samples (use .pfm or .r32 for float)",
                        path);
    static const int color[5] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                 PNG_COLOR_TYPE_RGBA};
    char message[200] = "";
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, message, png_error_fn, png_warning_fn);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    uint8_t *volatile buf = NULL;
    if (!png || !info) {
        png_destroy_write_struct(&png, &info);
        return geo_fail_oom();
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        geo_free(im->allocator, buf, (size_t)im->width * im->channels * 2);
        return geo_fail(GEO_ERR_IO, "%s: PNG: %s", path, message);
    }
    png_init_io(png, out);
    png_set_IHDR(png, info, im->width, im->height, im->type == GEO_PIXEL_U8 ? 8 : 16, color[im->channels],
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, 6);
    png_write_info(png, info);
    size_t samples = (size_t)im->width * im->channels;
    buf = geo_alloc(im->allocator, samples * 2);
    if (!buf)
        png_error(png, "out of memory");
    for (uint32_t y = 0; y < im->height; y++) {
        const void *row = geo_image_row(im, y);
        if (im->type == GEO_PIXEL_U8) {
            memcpy(buf, row, samples);
        } else { /* PNG's 16-bit samples are big-endian */
            for (size_t i = 0; i < samples; i++) {
                uint16_t v = ((const uint16_t *)row)[i];
                buf[2 * i] = (uint8_t)(v >> 8);
                buf[2 * i + 1] = (uint8_t)v;
            }
        }
        png_write_row(png, buf);
    }
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    geo_free(im->allocator, buf, samples * 2);
    return GEO_OK;
}
#endif

geo_status geo_image_write(const char *path, const geo_image *im, geo_image_format format)
{
    if (format == GEO_IMAGE_AUTO)
        format = geo_image_format_from_path(path);
    if (format == GEO_IMAGE_AUTO)
        return geo_fail(GEO_ERR_UNSUPPORTED, "%s: unknown image format (use .png, .pgm, .ppm, .pfm, .r16, .r32)",
                        path);
#if !defined(GEO_HAVE_PNG)
    if (format == GEO_IMAGE_PNG)
        return geo_fail(GEO_ERR_UNSUPPORTED, "%s: this build has no libpng", path);
#endif
    /* Check what can be checked before creating the temp file. */
    if (format == GEO_IMAGE_PNG && im->type == GEO_PIXEL_F32)
        return geo_fail(GEO_ERR_INVALID_ARGUMENT, "%s: PNG needs 8 or 16-bit samples (use .pfm or .r32 for float)",
                        path);
    geo_output out;
    geo_status s = geo_output_open(&out, path, im->allocator);
    if (s)
        return s;
    switch (format) {
    case GEO_IMAGE_PNM: s = write_pnm(out.file, im, path); break;
    case GEO_IMAGE_PFM: s = write_pfm(out.file, im, path); break;
    case GEO_IMAGE_RAW: s = write_raw(out.file, im, path); break;
#if defined(GEO_HAVE_PNG)
    case GEO_IMAGE_PNG: s = write_png(out.file, im, path); break;
#endif
    default: s = geo_fail(GEO_ERR_UNSUPPORTED, "%s: unsupported image format", path); break;
    }
    if (s) {
        geo_output_abort(&out);
        return s;
    }
    return geo_output_commit(&out);
}

/* ---- readers ------------------------------------------------------------ */

/* Reads a whitespace-separated unsigned header field (skipping # comments). */
static bool pnm_field(FILE *in, unsigned long *out)
{
    int c = fgetc(in);
    for (;;) {
        while (c != EOF && isspace(c))
            c = fgetc(in);
        if (c != '#')
            break;
        while (c != EOF && c != '\n')
            c = fgetc(in);
    }
    if (c == EOF || !isdigit(c))
        return false;
    unsigned long v = 0;
    while (c != EOF && isdigit(c)) {
        if (v > 100000000ul)
            return false;
        v = v * 10 + (unsigned long)(c - '0');
        c = fgetc(in);
    }
    *out = v;
    return c != EOF && isspace(c); /* exactly one whitespace before the raster */
}

static geo_status read_pnm(FILE *in, const char *path, int kind, uint64_t limit, geo_image **out)
{
    unsigned long w, h, maxval;
    if (!pnm_field(in, &w) || !pnm_field(in, &h) || !pnm_field(in, &maxval) || maxval < 1 || maxval > 65535)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: malformed PGM/PPM header", path);
    geo_image *im;
    geo_status s = geo_image_create(NULL, (uint32_t)(w > 70000 ? 70000 : w), (uint32_t)(h > 70000 ? 70000 : h),
                                    kind == '5' ? 1 : 3, maxval > 255 ? GEO_PIXEL_U16 : GEO_PIXEL_U8, limit, &im);
    if (s)
        return s;
    size_t samples = (size_t)im->width * im->channels, size = geo_pixel_type_size(im->type);
    for (uint32_t y = 0; y < im->height; y++) {
        uint8_t *row = geo_image_row(im, y);
        if (fread(row, size, samples, in) != samples) {
            geo_image_destroy(im);
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: truncated raster at row %u", path, y);
        }
        if (size == 2)
            for (size_t i = 0; i < samples; i++) {
                uint16_t v = (uint16_t)(row[2 * i] << 8 | row[2 * i + 1]);
                memcpy(row + 2 * i, &v, 2);
            }
    }
    *out = im;
    return GEO_OK;
}

static geo_status read_pfm(FILE *in, const char *path, int kind, uint64_t limit, geo_image **out)
{
    unsigned long w, h;
    char scale_text[64];
    if (!pnm_field(in, &w) || !pnm_field(in, &h) || fscanf(in, "%63s", scale_text) != 1 || fgetc(in) == EOF)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: malformed PFM header", path);
    double scale = strtod(scale_text, NULL);
    if (scale == 0.0 || !isfinite(scale))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: malformed PFM scale '%s'", path, scale_text);
    bool little = scale < 0.0;
    geo_image *im;
    geo_status s = geo_image_create(NULL, (uint32_t)(w > 70000 ? 70000 : w), (uint32_t)(h > 70000 ? 70000 : h),
                                    kind == 'f' ? 1 : 3, GEO_PIXEL_F32, limit, &im);
    if (s)
        return s;
    size_t samples = (size_t)im->width * im->channels;
    for (uint32_t r = 0; r < im->height; r++) {
        uint8_t *row = geo_image_row(im, im->height - 1 - r);
        if (fread(row, 4, samples, in) != samples) {
            geo_image_destroy(im);
            return geo_fail(GEO_ERR_INVALID_DATA, "%s: truncated raster", path);
        }
        for (size_t i = 0; i < samples; i++) {
            uint8_t *p = row + 4 * i;
            uint32_t bits = little ? (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24
                                   : (uint32_t)p[3] | (uint32_t)p[2] << 8 | (uint32_t)p[1] << 16 | (uint32_t)p[0] << 24;
            memcpy(p, &bits, 4);
        }
    }
    *out = im;
    return GEO_OK;
}

#if defined(GEO_HAVE_PNG)
static geo_status read_png(const char *path, uint64_t limit, geo_image **out)
{
    png_image image;
    memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&image, path))
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: PNG: %s", path, image.message);
    uint32_t channels = PNG_IMAGE_SAMPLE_CHANNELS(image.format);
    bool wide = PNG_IMAGE_SAMPLE_COMPONENT_SIZE(image.format) == 2;
    image.format = (channels >= 3 ? PNG_FORMAT_FLAG_COLOR : 0) | (channels == 2 || channels == 4 ? PNG_FORMAT_FLAG_ALPHA : 0) |
                   (wide ? PNG_FORMAT_FLAG_LINEAR : 0);
    geo_image *im;
    geo_status s = geo_image_create(NULL, image.width, image.height, channels, wide ? GEO_PIXEL_U16 : GEO_PIXEL_U8,
                                    limit, &im);
    if (s) {
        png_image_free(&image);
        return s;
    }
    if (!png_image_finish_read(&image, NULL, im->data, (png_int_32)im->stride / (wide ? 2 : 1), NULL)) {
        geo_image_destroy(im);
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: PNG: %s", path, image.message);
    }
    *out = im;
    return GEO_OK;
}
#endif

geo_status geo_image_read(const char *path, uint64_t limit, geo_image **out)
{
    *out = NULL;
    FILE *in = fopen(path, "rb");
    if (!in)
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    unsigned char magic[8] = {0};
    size_t got = fread(magic, 1, 8, in);
    geo_status s;
    if (got == 8 && !memcmp(magic, "\x89PNG\r\n\x1a\n", 8)) {
        fclose(in);
#if defined(GEO_HAVE_PNG)
        return read_png(path, limit, out);
#else
        return geo_fail(GEO_ERR_UNSUPPORTED, "%s: this build has no libpng", path);
#endif
    }
    if (got >= 3 && magic[0] == 'P' && (magic[1] == '5' || magic[1] == '6' || magic[1] == 'f' || magic[1] == 'F')) {
        fseek(in, 2, SEEK_SET);
        s = magic[1] == 'f' || magic[1] == 'F' ? read_pfm(in, path, magic[1], limit, out)
                                               : read_pnm(in, path, magic[1], limit, out);
    } else {
        s = geo_fail(GEO_ERR_UNSUPPORTED, "%s: not a PNG, binary PGM/PPM or PFM file", path);
    }
    fclose(in);
    return s;
}
