/* Names of a public enum whose values count from 0: one table, indexed by
 * value, serves both its geo_xxx_name() and its geo_xxx_parse(). */
#ifndef GEO_INTERNAL_ENUM_NAMES_H
#define GEO_INTERNAL_ENUM_NAMES_H

#include <stddef.h>
#include <string.h>

#define GEO_COUNT_OF(array) (sizeof(array) / sizeof((array)[0]))

/* names[value], or "unknown" for a value outside the table. */
static inline const char *geo_enum_name(const char *const *names, size_t count, int value)
{
    return value >= 0 && (size_t)value < count ? names[value] : "unknown";
}

/* The value called `name`, or -1. */
static inline int geo_enum_parse(const char *const *names, size_t count, const char *name)
{
    for (size_t i = 0; i < count; i++)
        if (strcmp(name, names[i]) == 0)
            return (int)i;
    return -1;
}

#endif
