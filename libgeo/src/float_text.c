/* Locale-independent float parsing and shortest round-trip formatting.
 * This first version leans on the C library in the "C" locale; it is
 * correct but not fast. */
#define _GNU_SOURCE
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal/float_text.h"

static bool copy_number(const char *p, const char *end, char *buf, size_t size, const char **stop)
{
    size_t n = 0;
    const char *q = p;
    while (q < end && n + 1 < size && (strchr("0123456789+-.eE", *q) != NULL) && *q)
        buf[n++] = *q++;
    buf[n] = '\0';
    *stop = q;
    return n > 0;
}

bool geo_parse_double(const char *p, const char *end, double *out, const char **next)
{
    char buf[512];
    const char *stop;
    if (!copy_number(p, end, buf, sizeof buf, &stop))
        return false;
    locale_t c = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
    char *e;
    double v = strtod_l(buf, &e, c);
    freelocale(c);
    if (e == buf || !isfinite(v))
        return false;
    *out = v;
    if (next)
        *next = p + (e - buf);
    return true;
}

bool geo_parse_float(const char *p, const char *end, float *out, const char **next)
{
    char buf[512];
    const char *stop;
    if (!copy_number(p, end, buf, sizeof buf, &stop))
        return false;
    locale_t c = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
    char *e;
    float v = strtof_l(buf, &e, c);
    freelocale(c);
    if (e == buf || !isfinite(v))
        return false;
    *out = v;
    if (next)
        *next = p + (e - buf);
    return true;
}

int geo_format_float(char *buf, float value)
{
    locale_t c = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
    locale_t old = uselocale(c);
    int n = 0;
    for (int prec = 1; prec <= 9; prec++) {
        n = snprintf(buf, GEO_FLOAT_TEXT_MAX, "%.*g", prec, (double)value);
        if (strtof(buf, NULL) == value)
            break;
    }
    uselocale(old);
    freelocale(c);
    return n;
}
