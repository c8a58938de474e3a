/* Image buffers and image files: PNG (libpng, 8/16-bit), PGM/PPM (8/16-bit),
 * PFM (float) and RAW (headerless little-endian samples: .r8, .r16, .r32, .raw).
 * Shared by terrain, fractals and the renderer.
 *
 * An image is `height` rows of `width` pixels of `channels` interleaved
 * samples (1 gray, 2 gray+alpha, 3 RGB, 4 RGBA) of one sample type; row y
 * starts at (char *)data + y * stride and row 0 is the top row. Writers are
 * atomic (temp file + rename) and "-" means standard output.
 */
#ifndef GEO_RASTER_H
#define GEO_RASTER_H

#include <stddef.h>
#include <stdint.h>

#include "geo/core.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum geo_pixel_type {
    GEO_PIXEL_U8 = 0,
    GEO_PIXEL_U16 = 1,
    GEO_PIXEL_F32 = 2
} geo_pixel_type;

typedef struct geo_image {
    uint32_t width, height, channels;
    geo_pixel_type type;
    size_t stride; /* bytes per row */
    void *data;
    const geo_allocator *allocator;
} geo_image;

/* Bytes of one sample of `type`. */
size_t geo_pixel_type_size(geo_pixel_type type);

/* Default limit on an image's bytes (1 GiB); checked before allocating. */
#define GEO_IMAGE_MEMORY_LIMIT_DEFAULT GEO_MEMORY_LIMIT_DEFAULT

/* A zeroed image; channels 1..4, sides 1..65535. memory_limit 0: the default. */
geo_status geo_image_create(const geo_allocator *allocator, uint32_t width, uint32_t height, uint32_t channels,
                            geo_pixel_type type, uint64_t memory_limit, geo_image **out);
void geo_image_destroy(geo_image *image);

static inline void *geo_image_row(const geo_image *image, uint32_t y)
{
    return (char *)image->data + (size_t)y * image->stride;
}

/* A one-channel image from a row-major float grid: F32 copies the values,
 * U8 / U16 map [lo, hi] linearly onto [0, 255] / [0, 65535] (rounded,
 * clamped). lo == hi maps everything to 0. */
geo_status geo_image_from_floats(const float *values, uint32_t width, uint32_t height, float lo, float hi,
                                 geo_pixel_type type, geo_image **out);

typedef enum geo_image_format {
    GEO_IMAGE_AUTO = 0, /* from the extension */
    GEO_IMAGE_PNG,
    GEO_IMAGE_PNM,      /* .pgm (1 channel) / .ppm (3 channels), binary, 8 or 16-bit */
    GEO_IMAGE_PFM,      /* .pfm, 1 or 3 float channels */
    GEO_IMAGE_RAW       /* .raw / .r8 / .r16 / .r32: samples only, little-endian */
} geo_image_format;

/* Format from a path's extension (case-insensitive); GEO_IMAGE_AUTO when unknown. */
geo_image_format geo_image_format_from_path(const char *path);

/* Writes atomically. PNG takes U8/U16, PNM U8/U16 with 1 or 3 channels, PFM
 * F32 with 1 or 3 channels, RAW anything (.r8 / .r16 / .r32 require U8 / U16
 * / F32). A mismatch is GEO_ERR_INVALID_ARGUMENT. Without libpng PNG is
 * GEO_ERR_UNSUPPORTED. */
geo_status geo_image_write(const char *path, const geo_image *image, geo_image_format format);

/* Reads PNG (any colour type, converted to 8/16-bit with the file's channels
 * minus palette), PGM/PPM (P5/P6) and PFM. Sizes are checked against
 * memory_limit (0: default) before allocating. */
geo_status geo_image_read(const char *path, uint64_t memory_limit, geo_image **out);

#ifdef __cplusplus
}
#endif

#endif /* GEO_RASTER_H */
