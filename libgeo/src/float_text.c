/* Locale-independent float text conversion.
 *
 * Parsing: the decimal text is scanned once into a 19-digit integer
 * significand w and a power of ten e (value = w * 10^e, plus a flag for
 * dropped nonzero digits). Most inputs then take an exact fast path (Clinger):
 * when w and 10^|e| are both exactly representable, a single IEEE multiply or
 * divide is correctly rounded. A wider intermediate (double for float, the
 * x87 64-bit significand for both) is used next: its one rounding can only
 * change the final result when it lands exactly on a midpoint between two
 * targets, which is detected. Anything else (rare: huge exponents, more than
 * 19 digits near a tie) goes to strtof_l / strtod_l in a "C" locale made for
 * that call, so the result never depends on the process locale.
 *
 * Formatting: Ryu (Adams, "Ryū: fast float-to-string conversion", PLDI 2018)
 * for binary32 gives the shortest decimal significand that reads back as the
 * same float, picking the one closest to the exact value; the digits are then
 * laid out in fixed or scientific notation, whichever is shorter (fixed wins
 * near ties, it reads better in OBJ files).
 */
#define _GNU_SOURCE /* strtof_l / strtod_l / newlocale */
#include <float.h>
#include <locale.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "internal/float_text.h"
#include "internal/int_text.h"

/* ---- parsing ------------------------------------------------------------ */

typedef struct decimal {
    uint64_t significand; /* first 19 significant digits */
    int64_t exponent10;   /* value = significand * 10^exponent10 (+ dropped digits) */
    bool truncated;       /* nonzero digits beyond the 19th were dropped */
    bool negative;
} decimal;

#define MAX_DIGITS 19
#define EXPONENT_CLAMP 100000 /* beyond any float/double range; avoids overflow */

static inline bool is_digit(char c) { return (unsigned char)(c - '0') < 10; }

/* Scans the grammar [+-]? (digits [. digits?] | . digits) ([eE] [+-]? digits)?.
 * An 'e' not followed by digits ends the number before the 'e', as strtod does. */
static bool scan_decimal(const char *p, const char *end, decimal *d, const char **next)
{
    bool negative = false;
    if (p < end && (*p == '+' || *p == '-')) {
        negative = *p == '-';
        p++;
    }
    uint64_t w = 0;
    int digits = 0;
    int64_t e = 0;
    bool any = false, truncated = false;
    while (p < end && is_digit(*p)) {
        unsigned c = (unsigned)(*p - '0');
        if (digits < MAX_DIGITS) {
            w = w * 10 + c;
            digits += w != 0;
        } else {
            e++;
            truncated |= c != 0;
        }
        p++;
        any = true;
    }
    if (p < end && *p == '.') {
        p++;
        while (p < end && is_digit(*p)) {
            unsigned c = (unsigned)(*p - '0');
            if (digits < MAX_DIGITS) {
                w = w * 10 + c;
                digits += w != 0;
                e--;
            } else {
                truncated |= c != 0;
            }
            p++;
            any = true;
        }
    }
    if (!any)
        return false;
    if (p < end && (*p == 'e' || *p == 'E')) {
        const char *q = p + 1;
        bool eneg = false;
        if (q < end && (*q == '+' || *q == '-')) {
            eneg = *q == '-';
            q++;
        }
        if (q < end && is_digit(*q)) {
            int64_t x = 0;
            while (q < end && is_digit(*q)) {
                if (x < EXPONENT_CLAMP)
                    x = x * 10 + (*q - '0');
                q++;
            }
            e += eneg ? -x : x;
            p = q;
        }
    }
    d->significand = w;
    d->exponent10 = e;
    d->truncated = truncated;
    d->negative = negative;
    *next = p;
    return true;
}

static const float float_pow10[] = {1e0f, 1e1f, 1e2f, 1e3f, 1e4f, 1e5f, 1e6f, 1e7f, 1e8f, 1e9f, 1e10f};
static const double double_pow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                      1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                      1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/* The x87 extended format holds every 64-bit integer and 10^k up to 10^27
 * (5^27 < 2^64) exactly. */
#if LDBL_MANT_DIG >= 64 && FLT_EVAL_METHOD == 0
#define HAVE_WIDE_PATH 1
static const long double wide_pow10[] = {
    1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,  1e7L,  1e8L,  1e9L,  1e10L, 1e11L, 1e12L, 1e13L,
    1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L, 1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L};
#define WIDE_MAX_EXP10 27

static inline long double wide_scale(uint64_t w, int64_t e)
{
    long double x = (long double)w;
    return e < 0 ? x / wide_pow10[-e] : x * wide_pow10[e];
}

/* Rounds the once-rounded wide value to float; false when that could differ
 * from rounding the exact value (the wide value sits on a float midpoint) or
 * when the result leaves the normal range (handled by the fallback). */
static bool wide_to_float(long double x, float *out)
{
    float f = (float)x;
    if (isinf(f) || fabsf(f) < FLT_MIN)
        return false;
    if ((long double)f != x) {
        float g = nextafterf(f, x > (long double)f ? INFINITY : -INFINITY);
        if (isinf(g) || ((long double)f + (long double)g) * 0.5L == x)
            return false;
    }
    *out = f;
    return true;
}

static bool wide_to_double(long double x, double *out)
{
    double f = (double)x;
    if (isinf(f) || fabs(f) < DBL_MIN)
        return false;
    if ((long double)f != x) {
        double g = nextafter(f, x > (long double)f ? INFINITY : -INFINITY);
        if (isinf(g) || ((long double)f + (long double)g) * 0.5L == x)
            return false;
    }
    *out = f;
    return true;
}
#endif

/* Copies the scanned text into a NUL-terminated buffer for the C library. */
static char *copy_text(const char *p, const char *stop, char *local, size_t local_size)
{
    size_t n = (size_t)(stop - p);
    char *buf = n < local_size ? local : malloc(n + 1);
    if (buf) {
        memcpy(buf, p, n);
        buf[n] = '\0';
    }
    return buf;
}

static bool fallback_float(const char *p, const char *stop, float *out)
{
    char local[128];
    char *text = copy_text(p, stop, local, sizeof local);
    if (!text)
        return false;
    bool ok = false;
    locale_t c = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
    if (c) {
        char *e;
        float v = strtof_l(text, &e, c);
        ok = e == text + (stop - p) && isfinite(v);
        if (ok)
            *out = v;
        freelocale(c);
    }
    if (text != local)
        free(text);
    return ok;
}

static bool fallback_double(const char *p, const char *stop, double *out)
{
    char local[128];
    char *text = copy_text(p, stop, local, sizeof local);
    if (!text)
        return false;
    bool ok = false;
    locale_t c = newlocale(LC_NUMERIC_MASK, "C", (locale_t)0);
    if (c) {
        char *e;
        double v = strtod_l(text, &e, c);
        ok = e == text + (stop - p) && isfinite(v);
        if (ok)
            *out = v;
        freelocale(c);
    }
    if (text != local)
        free(text);
    return ok;
}

bool geo_parse_float(const char *p, const char *end, float *out, const char **next)
{
    decimal d;
    const char *stop;
    if (!scan_decimal(p, end, &d, &stop))
        return false;
    uint64_t w = d.significand;
    int64_t e = d.exponent10;
    float v;
    if (w == 0) {
        v = 0.0f;
        goto done;
    }
#if FLT_EVAL_METHOD == 0
    if (!d.truncated) {
        if (w <= (1u << 24) && e >= -10 && e <= 10) {
            v = (float)w;
            v = e < 0 ? v / float_pow10[-e] : v * float_pow10[e];
            goto done;
        }
        if (w <= (UINT64_C(1) << 53) && e >= -22 && e <= 22) {
            /* Results lie in [1e-22, 2^53 * 1e22], inside float's normal
             * range, where every float midpoint is a double. */
            double x = (double)w;
            x = e < 0 ? x / double_pow10[-e] : x * double_pow10[e];
            uint64_t bits;
            memcpy(&bits, &x, sizeof bits);
            if ((bits & 0x1fffffffu) != 0x10000000u && x <= (double)FLT_MAX) {
                v = (float)x;
                goto done;
            }
        }
    }
#endif
#ifdef HAVE_WIDE_PATH
    if (e >= -WIDE_MAX_EXP10 && e <= WIDE_MAX_EXP10) {
        float lo, hi;
        if (wide_to_float(wide_scale(w, e), &lo)) {
            /* With dropped digits the value lies in [w, w+1) * 10^e: both ends
             * rounding alike pins the result (rounding is monotone). */
            if (!d.truncated || (wide_to_float(wide_scale(w + 1, e), &hi) && hi == lo)) {
                v = lo;
                goto done;
            }
        }
    }
#endif
    if (!fallback_float(p, stop, &v))
        return false;
    *out = v;
    if (next)
        *next = stop;
    return true;
done:
    *out = d.negative ? -v : v;
    if (next)
        *next = stop;
    return true;
}

bool geo_parse_double(const char *p, const char *end, double *out, const char **next)
{
    decimal d;
    const char *stop;
    if (!scan_decimal(p, end, &d, &stop))
        return false;
    uint64_t w = d.significand;
    int64_t e = d.exponent10;
    double v;
    if (w == 0) {
        v = 0.0;
        goto done;
    }
#if FLT_EVAL_METHOD == 0
    if (!d.truncated && w <= (UINT64_C(1) << 53) && e >= -22 && e <= 22) {
        v = (double)w;
        v = e < 0 ? v / double_pow10[-e] : v * double_pow10[e];
        goto done;
    }
#endif
#ifdef HAVE_WIDE_PATH
    if (e >= -WIDE_MAX_EXP10 && e <= WIDE_MAX_EXP10) {
        double lo, hi;
        if (wide_to_double(wide_scale(w, e), &lo)) {
            if (!d.truncated || (wide_to_double(wide_scale(w + 1, e), &hi) && hi == lo)) {
                v = lo;
                goto done;
            }
        }
    }
#endif
    if (!fallback_double(p, stop, &v))
        return false;
    *out = v;
    if (next)
        *next = stop;
    return true;
done:
    *out = d.negative ? -v : v;
    if (next)
        *next = stop;
    return true;
}

/* ---- shortest formatting (Ryu, binary32) --------------------------------- */

/* pow5_inv_split[q] = floor(2^(bitlen(5^q) - 1 + 59) / 5^q) + 1 and
 * pow5_split[i] = 5^i scaled to its top 61 bits; generated with exact
 * integer arithmetic. */
#define POW5_INV_BITCOUNT 59
#define POW5_BITCOUNT 61
static const uint64_t pow5_inv_split[32] = {
    0x0800000000000001u, 0x0666666666666667u, 0x051eb851eb851eb9u,
    0x04189374bc6a7efau, 0x068db8bac710cb2au, 0x053e2d6238da3c22u,
    0x0431bde82d7b634eu, 0x06b5fca6af2bd216u, 0x055e63b88c230e78u,
    0x044b82fa09b5a52du, 0x06df37f675ef6eaeu, 0x057f5ff85e592558u,
    0x0465e6604b7a8447u, 0x0709709a125da071u, 0x05a126e1a84ae6c1u,
    0x0480ebe7b9d58567u, 0x0734aca5f6226f0bu, 0x05c3bd5191b525a3u,
    0x049c97747490eae9u, 0x0760f253edb4ab0eu, 0x05e72843249088d8u,
    0x04b8ed0283a6d3e0u, 0x078e480405d7b966u, 0x060b6cd004ac9452u,
    0x04d5f0a66a23a9dbu, 0x07bcb43d769f762bu, 0x063090312bb2c4efu,
    0x04f3a68dbc8f03f3u, 0x07ec3daf94180651u, 0x065697bfa9acd1dau,
    0x051212ffbaf0a7e2u, 0x040e7599625a1fe8u,
};
static const uint64_t pow5_split[48] = {
    0x1000000000000000u, 0x1400000000000000u, 0x1900000000000000u,
    0x1f40000000000000u, 0x1388000000000000u, 0x186a000000000000u,
    0x1e84800000000000u, 0x1312d00000000000u, 0x17d7840000000000u,
    0x1dcd650000000000u, 0x12a05f2000000000u, 0x174876e800000000u,
    0x1d1a94a200000000u, 0x12309ce540000000u, 0x16bcc41e90000000u,
    0x1c6bf52634000000u, 0x11c37937e0800000u, 0x16345785d8a00000u,
    0x1bc16d674ec80000u, 0x1158e460913d0000u, 0x15af1d78b58c4000u,
    0x1b1ae4d6e2ef5000u, 0x10f0cf064dd59200u, 0x152d02c7e14af680u,
    0x1a784379d99db420u, 0x108b2a2c28029094u, 0x14adf4b7320334b9u,
    0x19d971e4fe8401e7u, 0x1027e72f1f128130u, 0x1431e0fae6d7217cu,
    0x193e5939a08ce9dbu, 0x1f8def8808b02452u, 0x13b8b5b5056e16b3u,
    0x18a6e32246c99c60u, 0x1ed09bead87c0378u, 0x13426172c74d822bu,
    0x1812f9cf7920e2b6u, 0x1e17b84357691b64u, 0x12ced32a16a1b11eu,
    0x178287f49c4a1d66u, 0x1d6329f1c35ca4bfu, 0x125dfa371a19e6f7u,
    0x16f578c4e0a060b5u, 0x1cb2d6f618c878e3u, 0x11efc659cf7d4b8du,
    0x166bb7f0435c9e71u, 0x1c06a5ec5433c60du, 0x118427b3b4a05bc8u,
};

/* bit length of 5^e (1 for e = 0), floor(log10(2^e)), floor(log10(5^e)) */
static inline int32_t pow5_bits(int32_t e) { return (int32_t)(((uint32_t)e * 1217359u) >> 19) + 1; }
static inline uint32_t log10_pow2(int32_t e) { return ((uint32_t)e * 78913u) >> 18; }
static inline uint32_t log10_pow5(int32_t e) { return ((uint32_t)e * 732923u) >> 20; }

static inline uint32_t pow5_factor(uint32_t v)
{
    uint32_t count = 0;
    while (v % 5 == 0) {
        v /= 5;
        count++;
    }
    return count;
}
static inline bool multiple_of_pow5(uint32_t v, uint32_t p) { return pow5_factor(v) >= p; }
static inline bool multiple_of_pow2(uint32_t v, uint32_t p) { return (v & ((1u << p) - 1)) == 0; }

/* floor(m * factor / 2^shift) for a 64-bit factor, shift > 32, in 64-bit parts. */
static inline uint32_t mul_shift(uint32_t m, uint64_t factor, int32_t shift)
{
    uint64_t lo = (uint64_t)m * (uint32_t)factor;
    uint64_t hi = (uint64_t)m * (uint32_t)(factor >> 32);
    uint64_t sum = (lo >> 32) + hi;
    return (uint32_t)(sum >> (shift - 32));
}

/* Shortest decimal significand and exponent for a finite nonzero float
 * given by its IEEE fields: value = *digits * 10^*exponent10. */
static void shortest_decimal(uint32_t ieee_mantissa, uint32_t ieee_exponent, uint32_t *digits,
                             int32_t *exponent10)
{
    int32_t e2;
    uint32_t m2;
    if (ieee_exponent == 0) {
        e2 = 1 - 127 - 23 - 2;
        m2 = ieee_mantissa;
    } else {
        e2 = (int32_t)ieee_exponent - 127 - 23 - 2;
        m2 = (1u << 23) | ieee_mantissa;
    }
    /* Round-half-even input: the interval ends are inside when m2 is even. */
    const bool accept_bounds = (m2 & 1) == 0;
    /* The value and its interval (halfway to each neighbour), times 4. The
     * lower gap is half as wide at a power of two. */
    const uint32_t mv = 4 * m2;
    const uint32_t mp = 4 * m2 + 2;
    const uint32_t mm_shift = ieee_mantissa != 0 || ieee_exponent <= 1;
    const uint32_t mm = 4 * m2 - 1 - mm_shift;

    uint32_t vr, vp, vm;
    int32_t e10;
    bool vm_trailing_zeros = false, vr_trailing_zeros = false;
    uint8_t last_removed = 0;
    if (e2 >= 0) {
        const uint32_t q = log10_pow2(e2);
        e10 = (int32_t)q;
        const int32_t k = POW5_INV_BITCOUNT + pow5_bits((int32_t)q) - 1;
        const int32_t i = -e2 + (int32_t)q + k;
        vr = mul_shift(mv, pow5_inv_split[q], i);
        vp = mul_shift(mp, pow5_inv_split[q], i);
        vm = mul_shift(mm, pow5_inv_split[q], i);
        if (q != 0 && (vp - 1) / 10 <= vm / 10) {
            /* One more digit of vr is needed for rounding even if no digit
             * is removed in the loop below. */
            const int32_t l = POW5_INV_BITCOUNT + pow5_bits((int32_t)q - 1) - 1;
            last_removed = (uint8_t)(mul_shift(mv, pow5_inv_split[q - 1], -e2 + (int32_t)q - 1 + l) % 10);
        }
        if (q <= 9) {
            /* At most one of mp, mv, mm is a multiple of 5. */
            if (mv % 5 == 0)
                vr_trailing_zeros = multiple_of_pow5(mv, q);
            else if (accept_bounds)
                vm_trailing_zeros = multiple_of_pow5(mm, q);
            else
                vp -= multiple_of_pow5(mp, q);
        }
    } else {
        const uint32_t q = log10_pow5(-e2);
        e10 = (int32_t)q + e2;
        const int32_t i = -e2 - (int32_t)q;
        const int32_t k = pow5_bits(i) - POW5_BITCOUNT;
        int32_t j = (int32_t)q - k;
        vr = mul_shift(mv, pow5_split[i], j);
        vp = mul_shift(mp, pow5_split[i], j);
        vm = mul_shift(mm, pow5_split[i], j);
        if (q != 0 && (vp - 1) / 10 <= vm / 10) {
            j = (int32_t)q - 1 - (pow5_bits(i + 1) - POW5_BITCOUNT);
            last_removed = (uint8_t)(mul_shift(mv, pow5_split[i + 1], j) % 10);
        }
        if (q <= 1) {
            /* mv = 4 * m2 has at least 2 trailing zero bits. */
            vr_trailing_zeros = true;
            if (accept_bounds)
                vm_trailing_zeros = mm_shift == 1;
            else
                vp--;
        } else if (q < 31) {
            vr_trailing_zeros = multiple_of_pow2(mv, q - 1);
        }
    }

    /* Drop digits while the interval still holds a shorter number. */
    int32_t removed = 0;
    uint32_t output;
    if (vm_trailing_zeros || vr_trailing_zeros) {
        while (vp / 10 > vm / 10) {
            vm_trailing_zeros &= vm % 10 == 0;
            vr_trailing_zeros &= last_removed == 0;
            last_removed = (uint8_t)(vr % 10);
            vr /= 10;
            vp /= 10;
            vm /= 10;
            removed++;
        }
        if (vm_trailing_zeros) {
            while (vm % 10 == 0) {
                vr_trailing_zeros &= last_removed == 0;
                last_removed = (uint8_t)(vr % 10);
                vr /= 10;
                vp /= 10;
                vm /= 10;
                removed++;
            }
        }
        if (vr_trailing_zeros && last_removed == 5 && vr % 2 == 0)
            last_removed = 4; /* exact tie: round half to even */
        output = vr + ((vr == vm && (!accept_bounds || !vm_trailing_zeros)) || last_removed >= 5);
    } else {
        while (vp / 10 > vm / 10) {
            last_removed = (uint8_t)(vr % 10);
            vr /= 10;
            vp /= 10;
            vm /= 10;
            removed++;
        }
        output = vr + (vr == vm || last_removed >= 5);
    }
    *digits = output;
    *exponent10 = e10 + removed;
}

static const char digit_pairs[200] = {
    '0','0','0','1','0','2','0','3','0','4','0','5','0','6','0','7','0','8','0','9',
    '1','0','1','1','1','2','1','3','1','4','1','5','1','6','1','7','1','8','1','9',
    '2','0','2','1','2','2','2','3','2','4','2','5','2','6','2','7','2','8','2','9',
    '3','0','3','1','3','2','3','3','3','4','3','5','3','6','3','7','3','8','3','9',
    '4','0','4','1','4','2','4','3','4','4','4','5','4','6','4','7','4','8','4','9',
    '5','0','5','1','5','2','5','3','5','4','5','5','5','6','5','7','5','8','5','9',
    '6','0','6','1','6','2','6','3','6','4','6','5','6','6','6','7','6','8','6','9',
    '7','0','7','1','7','2','7','3','7','4','7','5','7','6','7','7','7','8','7','9',
    '8','0','8','1','8','2','8','3','8','4','8','5','8','6','8','7','8','8','8','9',
    '9','0','9','1','9','2','9','3','9','4','9','5','9','6','9','7','9','8','9','9'};

static inline int decimal_length(uint32_t v)
{
    /* Ryu's output for binary32 has at most 9 digits */
    return v >= 100000000 ? 9 : v >= 10000000 ? 8 : v >= 1000000 ? 7 : v >= 100000 ? 6 : v >= 10000 ? 5 :
           v >= 1000 ? 4 : v >= 100 ? 3 : v >= 10 ? 2 : 1;
}

/* Writes the `length` digits of v ending just before dst + length. */
static inline void write_digits(char *dst, uint32_t v, int length)
{
    char *p = dst + length;
    while (v >= 100) {
        uint32_t r = v % 100;
        v /= 100;
        p -= 2;
        memcpy(p, digit_pairs + 2 * r, 2);
    }
    if (v >= 10) {
        p -= 2;
        memcpy(p, digit_pairs + 2 * v, 2);
    } else {
        *--p = (char)('0' + v);
    }
}

int geo_format_float(char *buf, float value)
{
    uint32_t bits;
    memcpy(&bits, &value, sizeof bits);
    const bool negative = bits >> 31;
    const uint32_t ieee_mantissa = bits & ((1u << 23) - 1);
    const uint32_t ieee_exponent = (bits >> 23) & 0xffu;
    char *p = buf;
    if (negative)
        *p++ = '-';
    if (ieee_exponent == 0xffu) {
        memcpy(p, ieee_mantissa ? "nan" : "inf", 4);
        return (int)(p - buf) + 3;
    }
    if (ieee_exponent == 0 && ieee_mantissa == 0) {
        *p++ = '0';
        *p = '\0';
        return (int)(p - buf);
    }
    uint32_t digits;
    int32_t e10;
    shortest_decimal(ieee_mantissa, ieee_exponent, &digits, &e10);
    const int length = decimal_length(digits);
    const int point = length + e10; /* decimal point position after the first `point` digits */
    const int sci_exp = point - 1;
    const int sci_abs = sci_exp < 0 ? -sci_exp : sci_exp;
    const int sci_len = length + (length > 1) + 1 + (sci_exp < 0) + (sci_abs >= 10 ? 2 : 1);
    const int fixed_len = point > 0 ? (e10 >= 0 ? point : length + 1) : 2 - point + length;
    if (fixed_len <= sci_len + 2) {
        if (point <= 0) {
            /* 0.000ddd */
            *p++ = '0';
            *p++ = '.';
            for (int i = 0; i < -point; i++)
                *p++ = '0';
            write_digits(p, digits, length);
            p += length;
        } else if (e10 >= 0) {
            /* ddd000 */
            write_digits(p, digits, length);
            p += length;
            for (int i = 0; i < e10; i++)
                *p++ = '0';
        } else {
            /* dd.ddd: the digits one place right, then the integer part moved in front of the point */
            write_digits(p + 1, digits, length);
            memmove(p, p + 1, (size_t)point);
            p[point] = '.';
            p += length + 1;
        }
    } else {
        char tmp[10];
        write_digits(tmp, digits, length);
        *p++ = tmp[0];
        if (length > 1) {
            *p++ = '.';
            memcpy(p, tmp + 1, (size_t)(length - 1));
            p += length - 1;
        }
        *p++ = 'e';
        if (sci_exp < 0)
            *p++ = '-';
        if (sci_abs >= 10) {
            memcpy(p, digit_pairs + 2 * sci_abs, 2);
            p += 2;
        } else {
            *p++ = (char)('0' + sci_abs);
        }
    }
    *p = '\0';
    return (int)(p - buf);
}

/* ---- integers (internal/int_text.h) ------------------------------------- */

geo_int_result geo_parse_uint64(const char *p, const char *end, uint64_t *out, const char **next)
{
    if (p < end && *p == '+')
        p++;
    if (p >= end || !is_digit(*p)) {
        *next = p;
        return GEO_INT_MALFORMED;
    }
    uint64_t v = 0;
    bool overflow = false;
    for (; p < end && is_digit(*p); p++) {
        unsigned d = (unsigned)(*p - '0');
        if (v > (UINT64_MAX - d) / 10)
            overflow = true; /* keep scanning: *next ends the whole number */
        else
            v = v * 10 + d;
    }
    *next = p;
    if (overflow)
        return GEO_INT_OVERFLOW;
    *out = v;
    return GEO_INT_OK;
}

geo_int_result geo_parse_int64(const char *p, const char *end, int64_t *out, const char **next)
{
    bool negative = p < end && *p == '-';
    if (negative && p + 1 < end && p[1] == '+') {
        *next = p + 1;
        return GEO_INT_MALFORMED; /* "-+5" */
    }
    uint64_t v;
    geo_int_result r = geo_parse_uint64(negative ? p + 1 : p, end, &v, next);
    if (r)
        return r;
    uint64_t limit = negative ? (uint64_t)INT64_MAX + 1 : (uint64_t)INT64_MAX;
    if (v > limit)
        return GEO_INT_OVERFLOW;
    *out = !negative ? (int64_t)v : v > (uint64_t)INT64_MAX ? INT64_MIN : -(int64_t)v;
    return GEO_INT_OK;
}
