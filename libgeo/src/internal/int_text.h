/* Checked decimal integers: the one conversion from text to an integer that
 * every text reader uses (PLY header and ASCII body, OFF, and the token
 * helpers of format_io.h), so that no count or index wraps. A digit string
 * past the type's range is an error, never a value modulo 2^64: a face index
 * 18446744073709551616 read as 0 would be accepted as a valid mesh. */
#ifndef GEO_INTERNAL_INT_TEXT_H
#define GEO_INTERNAL_INT_TEXT_H

#include <stdint.h>

typedef enum geo_int_result {
    GEO_INT_OK = 0,
    GEO_INT_MALFORMED, /* no digits where a number should start */
    GEO_INT_OVERFLOW   /* digits, but a value past the type's range */
} geo_int_result;

/* Parses an optional '+' and decimal digits at p (not past end) into *out;
 * *next is the first character after the digits (also on overflow, so a
 * caller can quote the whole number). Leading zeros are fine. */
geo_int_result geo_parse_uint64(const char *p, const char *end, uint64_t *out, const char **next);
/* As geo_parse_uint64 with an optional '-' too; INT64_MIN..INT64_MAX. */
geo_int_result geo_parse_int64(const char *p, const char *end, int64_t *out, const char **next);

#endif
