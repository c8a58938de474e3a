/* A 2D overlay over the rendered scene: solid rectangles and bitmap-font
 * text (§11.5) in window pixels, with its own small GL program, drawn with
 * alpha blending and no depth test after the scene. */
#ifndef GEO_VIEWER_OVERLAY_H
#define GEO_VIEWER_OVERLAY_H

#include <stdint.h>

#include "geo/core.h"
#include "gl.h"

typedef struct geo_overlay geo_overlay;

/* Needs a current GL 3.3 core context (the one the overlay is drawn in). */
geo_status geo_overlay_create(const geo_gl *gl, geo_overlay **out);
void geo_overlay_destroy(geo_overlay *overlay);

/* Starts a new overlay for a width x height framebuffer (forgets the last one). */
void geo_overlay_begin(geo_overlay *overlay, uint32_t width, uint32_t height);
/* Coordinates in pixels from the top left corner; rgba in 0..1. */
void geo_overlay_rect(geo_overlay *overlay, float x, float y, float w, float h, const float rgba[4]);
/* One line of text with its cell's top left at (x, y), each font pixel
 * `scale` x `scale` window pixels. Returns the width drawn in pixels. */
float geo_overlay_text(geo_overlay *overlay, float x, float y, int scale, const float rgba[4], const char *text);
/* Width in pixels of a line of text at this scale. */
float geo_overlay_text_width(const char *text, int scale);
/* Draws what was queued into the bound framebuffer. */
geo_status geo_overlay_draw(geo_overlay *overlay);

#endif
