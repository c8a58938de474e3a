/* Texture images: PNG (libpng) and JPEG (libjpeg-turbo) decoded from memory
 * or from a file into RGBA8, for renderers (book §10.2: the texture as an
 * array of texels).
 *
 * Contract
 * - Every decoder gives a geo_image of 4 channels, GEO_PIXEL_U8, rows top
 *   first (geo/raster.h), freed by geo_image_destroy. Grey, grey+alpha, RGB,
 *   RGBA and palette files at 1..16 bits are expanded: grey g becomes
 *   (g, g, g), a missing alpha 255, a palette's tRNS alpha kept, 16-bit
 *   samples rounded to 8 bits (v * 255 / 65535). CMYK JPEGs are refused.
 * - The declared size is checked before any allocation: sides 1..65535 and
 *   width * height * 4 bytes within options->memory_limit (0: the library's
 *   GEO_MEMORY_LIMIT_DEFAULT). 0x0, absurd sizes, wrong magic and truncated
 *   or corrupt data are errors (GEO_ERR_INVALID_DATA, GEO_ERR_LIMIT) naming
 *   `name`; no image is returned then (*out is NULL), so no caller ever sees
 *   texels the file did not define. A file that decodes with warnings
 *   (a bad CRC in an ancillary chunk) is returned.
 * - Without libpng / libjpeg in the build the matching decoder returns
 *   GEO_ERR_UNSUPPORTED; geo_image_codec_available tells which are in.
 * - Nothing is printed; messages go to geo_last_error(). Reentrant.
 *
 * Entry points
 *   geo_image_decode, geo_image_decode_file      by magic bytes: PNG or JPEG
 *   geo_image_decode_png, geo_image_decode_jpeg  one codec
 *   geo_image_codec_of, geo_image_codec_available, geo_image_codec_name
 */
#ifndef GEO_IMAGE_H
#define GEO_IMAGE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "geo/core.h"
#include "geo/raster.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum geo_image_codec {
    GEO_IMAGE_CODEC_UNKNOWN = 0,
    GEO_IMAGE_CODEC_PNG,
    GEO_IMAGE_CODEC_JPEG
} geo_image_codec;
/* "unknown", "png", "jpeg". */
const char *geo_image_codec_name(geo_image_codec codec);
/* The codec whose magic bytes `data` starts with (PNG's 8-byte signature,
 * JPEG's SOI marker FF D8 FF), or UNKNOWN. */
geo_image_codec geo_image_codec_of(const void *data, size_t size);
/* Whether this build decodes `codec`. */
bool geo_image_codec_available(geo_image_codec codec);

/* Zero-initialisable: a zeroed struct means the defaults. */
typedef struct geo_image_decode_options {
    uint64_t memory_limit;            /* bytes of decoded texels; 0: GEO_MEMORY_LIMIT_DEFAULT */
    const geo_allocator *allocator;   /* for the image; NULL: the C library */
} geo_image_decode_options;
geo_image_decode_options geo_image_decode_options_default(void);

/* What the file said about itself. */
typedef struct geo_image_info {
    geo_image_codec codec;
    uint32_t width, height;
    uint32_t channels;  /* in the file: 1 grey, 2 grey+alpha, 3 RGB / palette without tRNS, 4 with alpha */
    uint32_t bit_depth; /* bits per sample in the file (1, 2, 4, 8, 16) */
    bool palette;
    /* The texels are sRGB-encoded, as nearly every texture is: true unless a
     * PNG declares a linear gamma (gAMA of 1.0, without an sRGB or iCCP
     * chunk). Renderers decode them before lighting, or shade in the same
     * display space. */
    bool srgb;
} geo_image_info;

/* Decodes `size` bytes of PNG or JPEG (by magic). `name` is used in
 * messages (NULL: "image"). `info` may be NULL. */
geo_status geo_image_decode(const void *data, size_t size, const char *name, const geo_image_decode_options *options,
                            geo_image **out, geo_image_info *info);
/* Reads the file (within the memory limit) and decodes it; a missing or
 * unreadable file is GEO_ERR_IO naming it. */
geo_status geo_image_decode_file(const char *path, const geo_image_decode_options *options, geo_image **out,
                                 geo_image_info *info);
geo_status geo_image_decode_png(const void *data, size_t size, const char *name,
                                const geo_image_decode_options *options, geo_image **out, geo_image_info *info);
geo_status geo_image_decode_jpeg(const void *data, size_t size, const char *name,
                                 const geo_image_decode_options *options, geo_image **out, geo_image_info *info);

#ifdef __cplusplus
}
#endif

#endif /* GEO_IMAGE_H */
