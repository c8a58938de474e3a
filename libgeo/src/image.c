/* Texture images: the codec by magic bytes, and files read whole before
 * decoding (book §10.2). The decoders are image_png.c and image_jpeg.c. */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "geo/image.h"
#include "internal/alloc.h"
#include "internal/error.h"
#include "internal/format_io.h"

static const char *const codec_names[] = {"unknown", "png", "jpeg"};

const char *geo_image_codec_name(geo_image_codec codec)
{
    return geo_enum_name(codec_names, GEO_COUNT_OF(codec_names), (int)codec);
}

geo_image_codec geo_image_codec_of(const void *data, size_t size)
{
    const unsigned char *b = data;
    if (size >= 8 && memcmp(b, "\x89PNG\r\n\x1a\n", 8) == 0)
        return GEO_IMAGE_CODEC_PNG;
    if (size >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF)
        return GEO_IMAGE_CODEC_JPEG;
    return GEO_IMAGE_CODEC_UNKNOWN;
}

bool geo_image_codec_available(geo_image_codec codec)
{
    switch (codec) {
#if defined(GEO_HAVE_PNG)
    case GEO_IMAGE_CODEC_PNG: return true;
#endif
#if defined(GEO_HAVE_JPEG)
    case GEO_IMAGE_CODEC_JPEG: return true;
#endif
    default: return false;
    }
}

geo_image_decode_options geo_image_decode_options_default(void)
{
    geo_image_decode_options o;
    memset(&o, 0, sizeof o);
    return o;
}

geo_status geo_image_decode(const void *data, size_t size, const char *name, const geo_image_decode_options *options,
                            geo_image **out, geo_image_info *info)
{
    *out = NULL;
    if (!name)
        name = "image";
    switch (geo_image_codec_of(data, size)) {
    case GEO_IMAGE_CODEC_PNG: return geo_image_decode_png(data, size, name, options, out, info);
    case GEO_IMAGE_CODEC_JPEG: return geo_image_decode_jpeg(data, size, name, options, out, info);
    default:
        return geo_fail(GEO_ERR_INVALID_DATA, "%s: not a PNG or JPEG image (%zu bytes, no PNG signature or JPEG SOI marker)",
                        name, size);
    }
}

geo_status geo_image_decode_file(const char *path, const geo_image_decode_options *options, geo_image **out,
                                 geo_image_info *info)
{
    *out = NULL;
    FILE *f = fopen(path, "rb");
    if (!f)
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    const geo_allocator *a = options ? options->allocator : NULL;
    /* The compressed bytes are held whole while decoding, within the same limit. */
    uint64_t limit = options && options->memory_limit ? options->memory_limit : GEO_MEMORY_LIMIT_DEFAULT;
    unsigned char *data;
    size_t size, capacity;
    geo_status s = geo_read_whole_stream(f, path, a, limit, &data, &size, &capacity);
    fclose(f);
    if (s)
        return s;
    s = geo_image_decode(data, size, path, options, out, info);
    geo_free(a, data, capacity);
    return s;
}
