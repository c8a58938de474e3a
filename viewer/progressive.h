/* Reading the progressive-mesh records `geo simplify --progressive` writes
 * (geo_progressive_write's "geopm 1" text), so geo-view can choose a level
 * of detail continuously. */
#ifndef GEO_VIEWER_PROGRESSIVE_H
#define GEO_VIEWER_PROGRESSIVE_H

#include <stdbool.h>

#include "geo/core.h"
#include "geo/lod.h"

/* Whether the file starts with the "geopm" signature. */
bool geo_view_is_progressive(const char *path);
/* Parses and validates the whole record (collapse targets below their
 * vertex, triangle levels ascending, indices in range); errors name
 * file:line. Free with geo_progressive_destroy. */
geo_status geo_view_progressive_read(const char *path, geo_progressive_mesh **out);

#endif
