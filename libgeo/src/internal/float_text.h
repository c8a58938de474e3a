/* Locale-independent float text conversion shared by every text reader and
 * writer (OBJ, MTL, OFF, PLY, STL, BPT, point lists). */
#ifndef GEO_INTERNAL_FLOAT_TEXT_H
#define GEO_INTERNAL_FLOAT_TEXT_H

#include <float.h>
#include <stdbool.h>
#include <stddef.h>
#include <string.h>

/* Parses a decimal float at p (not past end): optional sign, digits with an
 * optional '.', optional exponent; leading '.' and '+' accepted. The result is
 * correctly rounded (equal to strtod then round-to-float in the C locale).
 * Rejects nan/inf and values that overflow float. On success stores the value
 * and the first unparsed character in *next and returns true. */
bool geo_parse_float(const char *p, const char *end, float *out, const char **next);
/* geo_parse_float with its most common case inline, for the text readers'
 * inner loops: plain decimals of up to 18 digits without an exponent are
 * converted here (exactly as geo_parse_float does), anything else is passed
 * to it. Same contract and results. */
static inline bool geo_parse_float_inline(const char *p, const char *end, float *out, const char **next)
{
    const char *s = p;
    bool negative = false;
    if (s < end && (*s == '-' || *s == '+')) {
        negative = *s == '-';
        s++;
    }
    unsigned long long w = 0;
    int digits = 0, fraction = 0;
    while (s < end && (unsigned char)(*s - '0') < 10) {
        w = w * 10 + (unsigned)(*s++ - '0');
        digits++;
    }
    if (s < end && *s == '.') {
        s++;
        while (s < end && (unsigned char)(*s - '0') < 10) {
            w = w * 10 + (unsigned)(*s++ - '0');
            digits++;
            fraction++;
        }
    }
    if (digits == 0 || digits > 18 || (s < end && (*s == 'e' || *s == 'E')))
        return geo_parse_float(p, end, out, next);
#if FLT_EVAL_METHOD == 0
    static const float pow10f[] = {1e0f, 1e1f, 1e2f, 1e3f, 1e4f, 1e5f, 1e6f, 1e7f, 1e8f, 1e9f, 1e10f};
    if (w <= (1u << 24) && fraction <= 10) {
        /* both operands exact: one correctly rounded division */
        float v = (float)w / pow10f[fraction];
        *out = negative ? -v : v;
        if (next)
            *next = s;
        return true;
    }
    static const double pow10d[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,
                                    1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18};
    if (w <= (1ull << 53)) {
        /* Correctly rounded in double; rounding that to float is correct
         * unless the double sits exactly on a float midpoint (low 29 bits
         * 1000...0), which geo_parse_float resolves. */
        double x = (double)w / pow10d[fraction];
        unsigned long long bits;
        memcpy(&bits, &x, sizeof bits);
        if ((bits & 0x1fffffffu) != 0x10000000u && x >= 1e-18) {
            float v = (float)x;
            *out = negative ? -v : v;
            if (next)
                *next = s;
            return true;
        }
    }
#endif
    return geo_parse_float(p, end, out, next);
}

/* Same, in double precision (for formats that carry doubles). */
bool geo_parse_double(const char *p, const char *end, double *out, const char **next);

/* Writes the shortest decimal text that reads back as exactly `value`
 * (no locale, no trailing zeros, "-0" kept); returns its length. buf needs
 * GEO_FLOAT_TEXT_MAX bytes; the text is NUL-terminated. */
#define GEO_FLOAT_TEXT_MAX 24
int geo_format_float(char *buf, float value);

#endif
