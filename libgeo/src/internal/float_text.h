/* Locale-independent float text conversion shared by every text reader and
 * writer (OBJ, MTL, OFF, PLY, STL, BPT, point lists). */
#ifndef GEO_INTERNAL_FLOAT_TEXT_H
#define GEO_INTERNAL_FLOAT_TEXT_H

#include <stdbool.h>
#include <stddef.h>

/* Parses a decimal float at p (not past end): optional sign, digits with an
 * optional '.', optional exponent; leading '.' and '+' accepted. The result is
 * correctly rounded (equal to strtod then round-to-float in the C locale).
 * Rejects nan/inf and values that overflow float. On success stores the value
 * and the first unparsed character in *next and returns true. */
bool geo_parse_float(const char *p, const char *end, float *out, const char **next);
/* Same, in double precision (for formats that carry doubles). */
bool geo_parse_double(const char *p, const char *end, double *out, const char **next);

/* Writes the shortest decimal text that reads back as exactly `value`
 * (no locale, no trailing zeros, "-0" kept); returns its length. buf needs
 * GEO_FLOAT_TEXT_MAX bytes; the text is NUL-terminated. */
#define GEO_FLOAT_TEXT_MAX 24
int geo_format_float(char *buf, float value);

#endif
