/* Names of a public enum whose values count from 0: one table, indexed by
 * value, serves both its geo_xxx_name() and its geo_xxx_from_name(). */
#ifndef GEO_INTERNAL_ENUM_NAMES_H
#define GEO_INTERNAL_ENUM_NAMES_H

#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "internal/error.h"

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

/* The value called `name` into *value (left alone otherwise), or
 * GEO_ERR_INVALID_ARGUMENT with a message that lists the valid names:
 * "unknown strategy 'x' (expected balanced, first or random)". */
static inline geo_status geo_enum_from_name(const char *const *names, size_t count, const char *what,
                                            const char *name, int *value)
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

#endif
