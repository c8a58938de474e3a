/* Name tables of public enums (geo_enum_name / geo_enum_from_name in
 * geo/core.h): the lookups the library's own parsers need besides those. */
#ifndef GEO_INTERNAL_ENUM_NAMES_H
#define GEO_INTERNAL_ENUM_NAMES_H

#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "geo/core.h"

/* The value called `name`, or -1. */
static inline int geo_enum_parse(const char *const *names, size_t count, const char *name)
{
    for (size_t i = 0; i < count; i++)
        if (strcmp(name, names[i]) == 0)
            return (int)i;
    return -1;
}

/* "a, b or c" into buf, for the message of an unknown name. */
static inline const char *geo_enum_list(const char *const *names, size_t count, char *buf, size_t size)
{
    size_t used = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < count && used < size; i++) {
        const char *sep = i == 0 ? "" : i + 1 == count ? " or " : ", ";
        int n = snprintf(buf + used, size - used, "%s%s", sep, names[i]);
        if (n < 0)
            break;
        used += (size_t)n;
    }
    return buf;
}

#endif
