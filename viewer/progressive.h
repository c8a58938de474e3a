/* Progressive meshes in geo-view: `geo simplify --progressive` writes them
 * (geo_pm_write's "geopm 1" text) and geo_pm_read reads them, so geo-view
 * can choose a level of detail continuously. */
#ifndef GEO_VIEWER_PROGRESSIVE_H
#define GEO_VIEWER_PROGRESSIVE_H

#include <stdbool.h>

#include "geo/core.h"
#include "geo/lod.h"

/* Whether the file starts with the "geopm" signature. */
bool geo_view_is_progressive(const char *path);

#endif
