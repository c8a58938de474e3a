/* The viewer's built-in bitmap font (§11.5): 5x7 glyphs in a 6x8 cell. */
#ifndef GEO_VIEWER_FONT_H
#define GEO_VIEWER_FONT_H

#include <stdbool.h>

enum {
    GEO_FONT_FIRST = 32, /* printable ASCII; other bytes draw as '?' */
    GEO_FONT_LAST = 126,
    GEO_FONT_GLYPH_WIDTH = 5,
    GEO_FONT_GLYPH_HEIGHT = 7,
    GEO_FONT_CELL_WIDTH = 6, /* glyph plus one column / row of spacing */
    GEO_FONT_CELL_HEIGHT = 8
};

/* Whether pixel (x, y) of character c's glyph is inked (y = 0 is the top row). */
bool geo_font_pixel(int c, int x, int y);

#endif
