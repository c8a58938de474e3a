/* Telling a progressive mesh from a plain mesh by its signature; the
 * library reads it (geo_pm_read). */
#include <stdio.h>
#include <string.h>

#include "geo/core.h"
#include "progressive.h"

bool geo_view_is_progressive(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return false;
    char head[6] = "";
    size_t n = fread(head, 1, 5, f);
    fclose(f);
    return n == 5 && memcmp(head, "geopm", 5) == 0;
}
