/* Name tables of enums: geo_enum_name and geo_enum_from_name (geo/core.h). */
#include "internal/enum_names.h"
#include "internal/error.h"

const char *geo_enum_name(const char *const *names, size_t count, int value)
{
    return value >= 0 && (size_t)value < count ? names[value] : "unknown";
}

geo_status geo_enum_from_name(const char *const *names, size_t count, const char *what, const char *name,
                              int *value)
{
    int v = geo_enum_parse(names, count, name);
    if (v >= 0) {
        *value = v;
        return GEO_OK;
    }
    char list[512];
    return geo_fail(GEO_ERR_INVALID_ARGUMENT, "unknown %s '%s' (expected %s)", what, name,
                    geo_enum_list(names, count, list, sizeof list));
}
