/* Float text conversion: parsing checked against the C library's correctly
 * rounded strtof_l / strtod_l in the "C" locale, formatting checked by reading
 * back with strtof and by the shortest-length search with printf. */
#define _GNU_SOURCE /* strtof_l, newlocale */
#include "testutil.h"

#include <float.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal/float_text.h"
#include "internal/int_text.h"

#if defined(__SANITIZE_ADDRESS__)
#define SCALE 5
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SCALE 5
#endif
#endif
#ifndef SCALE
#define SCALE 1
#endif

/* SplitMix64: seeded, reproducible */
static uint64_t next_random(uint64_t *state)
{
    uint64_t z = (*state += 0x9e3779b97f4a7c15u);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9u;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebu;
    return z ^ (z >> 31);
}

static locale_t c_locale(void)
{
    static locale_t c;
    if (!c)
        c = newlocale(LC_ALL_MASK, "C", (locale_t)0);
    return c;
}

static bool same_float(float a, float b) { return memcmp(&a, &b, sizeof a) == 0; }
static bool same_double(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

/* Checks one string: parsed fully, equal bits to the C library, or rejected
 * exactly when the C library gives a non-finite value. */
static void check_parse(const char *text)
{
    const char *end = text + strlen(text);
    char *libc_end;
    float expect = strtof_l(text, &libc_end, c_locale());
    float got = 0;
    const char *next = NULL;
    bool ok = geo_parse_float(text, end, &got, &next);
    if (!isfinite(expect)) {
        if (ok)
            fail_msg("accepted out-of-range float '%s' as %a", text, (double)got);
    } else {
        if (!ok || next != libc_end || !same_float(got, expect))
            fail_msg("float '%s': got %a (ok %d, used %d chars), want %a (%d chars)", text, (double)got, ok,
                     ok ? (int)(next - text) : -1, (double)expect, (int)(libc_end - text));
    }
    double dexpect = strtod_l(text, &libc_end, c_locale());
    double dgot = 0;
    ok = geo_parse_double(text, end, &dgot, &next);
    if (!isfinite(dexpect)) {
        if (ok)
            fail_msg("accepted out-of-range double '%s'", text);
    } else if (!ok || next != libc_end || !same_double(dgot, dexpect)) {
        fail_msg("double '%s': got %a, want %a", text, dgot, dexpect);
    }
}

/* A random decimal string in the forms OBJ files use and some they rarely do. */
static void random_decimal(uint64_t *rng, char *out)
{
    uint64_t r = next_random(rng);
    char *p = out;
    switch (r & 3) {
    case 0: *p++ = '-'; break;
    case 1: if (r & 4) *p++ = '+'; break;
    default: break;
    }
    int digits = 1 + (int)(next_random(rng) % ((r >> 3) & 1 ? 9 : 25));
    int point = (int)(next_random(rng) % (uint64_t)(digits + 2)) - 1; /* -1: no point */
    for (int i = 0; i < digits; i++) {
        if (i == point)
            *p++ = '.';
        *p++ = (char)('0' + next_random(rng) % 10);
    }
    if (point == digits)
        *p++ = '.';
    if ((r >> 5) % 3 == 0)
        p += sprintf(p, "%c%s%d", (r >> 8) & 1 ? 'e' : 'E', (r >> 9) & 1 ? "-" : ((r >> 10) & 1 ? "+" : ""),
                     (int)(next_random(rng) % 50));
    *p = '\0';
}

static void test_parse_random_decimals(void **state)
{
    (void)state;
    uint64_t rng = 12345;
    char text[96];
    long count = 1000000 / SCALE;
    long double_rounding_disagreements = 0;
    for (long i = 0; i < count; i++) {
        random_decimal(&rng, text);
        check_parse(text);
        /* strtod then round to float differs from correct rounding only when
         * the double lands exactly on a float midpoint; count those cases. */
        float via_double = (float)strtod_l(text, NULL, c_locale());
        float direct = strtof_l(text, NULL, c_locale());
        if (isfinite(direct) && !same_float(via_double, direct))
            double_rounding_disagreements++;
    }
    print_message("%ld random decimals; %ld where strtod->float double-rounds\n", count,
                  double_rounding_disagreements);
}

/* The decimal expansion of a double, exact (glibc prints exact digits). */
static void exact_decimal(double x, char *out, size_t size) { snprintf(out, size, "%.780e", x); }

/* Replaces "d...d000e+X" by the next smaller decimal of the same length:
 * a number just below the exact value. */
static void just_below(char *s)
{
    char *e = strchr(s, 'e');
    char *last = e - 1;
    while (*last == '0' || *last == '.')
        last--;
    *last = (char)(*last - 1);
    for (char *q = last + 1; q < e; q++)
        if (*q != '.')
            *q = '9';
}

static void test_parse_halfway_cases(void **state)
{
    (void)state;
    uint64_t rng = 777;
    static char text[900];
    for (int i = 0; i < 20000 / SCALE; i++) {
        /* a float of any magnitude, and the midpoint to its upper neighbour */
        uint32_t bits = (uint32_t)next_random(&rng) & 0x7f7fffffu;
        float f;
        memcpy(&f, &bits, 4);
        float g = nextafterf(f, INFINITY);
        if (!isfinite(g))
            continue;
        double mid = ((double)f + (double)g) / 2; /* exact: 25 significant bits */
        exact_decimal(mid, text, sizeof text);
        check_parse(text); /* exactly halfway: ties to even */
        size_t n = strlen(text);
        char *e = strchr(text, 'e');
        /* just above: a nonzero digit far past the 19 kept digits */
        memmove(e + 1, e, strlen(e) + 1);
        *e = '1';
        check_parse(text);
        exact_decimal(mid, text, sizeof text);
        just_below(text);
        check_parse(text);
        /* halfway with the digits cut to 17 and 20 places: near-ties */
        char shortened[64];
        snprintf(shortened, sizeof shortened, "%.16e", mid);
        check_parse(shortened);
        snprintf(shortened, sizeof shortened, "%.19e", mid);
        check_parse(shortened);
        (void)n;
    }
    /* double midpoints too */
    for (int i = 0; i < 5000 / SCALE; i++) {
        uint64_t bits = next_random(&rng) & 0x7fefffffffffffffu;
        double d;
        memcpy(&d, &bits, 8);
        if (fabs(d) > 1e300 || fabs(d) < 1e-300)
            continue;
        long double mid = ((long double)d + (long double)nextafter(d, INFINITY)) / 2;
        snprintf(text, sizeof text, "%.780Le", mid);
        check_parse(text);
    }
}

static void test_parse_edge_cases(void **state)
{
    (void)state;
    static const char *good[] = {
        "0", "-0", "+0", ".5", "+.5", "-.5", "5.", "1e5", "1E-5", "1e+5", "00012.5000", "0.000000000000000000000001",
        "3.4028234e38", "3.40282356e38", "1.17549435e-38", "1.4e-45", "7e-46", "1e-50", "123456789012345678901234567890",
        "0.1", "0.2", "0.3", "16777217", "16777216.5", "9007199254740993", "1.00000005960464477539062500001",
        "1.000000059604644775390625", "2.5e-8", "4.9406564584124654e-324", "2.2250738585072011e-308",
        "1.7976931348623157e308", "0.08156099999999999", "-52.9283", "1e0000000000000000000000001",
        "1e-0000000000000000000000001", "0e999999999999", "123e-999999999"};
    for (size_t i = 0; i < sizeof good / sizeof good[0]; i++)
        check_parse(good[i]);
    float v;
    const char *next;
    static const char *bad[] = {"", "-", "+", ".", "-.", "e5", "nan", "inf", "-inf", "NaN", "infinity", "1e39",
                                "-3.5e38", "1e400", "x1"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        if (geo_parse_float(bad[i], bad[i] + strlen(bad[i]), &v, &next))
            fail_msg("'%s' should be rejected, got %a", bad[i], (double)v);
    }
    /* stops at the first character that is not part of the number */
    const char *t = "1.5e3x";
    assert_true(geo_parse_float(t, t + 6, &v, &next));
    assert_true(v == 1500.0f && next == t + 5);
    t = "2e";
    assert_true(geo_parse_float(t, t + 2, &v, &next));
    assert_true(v == 2.0f && next == t + 1);
    t = "7e+q";
    assert_true(geo_parse_float(t, t + 4, &v, &next));
    assert_true(v == 7.0f && next == t + 1);
    /* respects `end` */
    t = "12345";
    assert_true(geo_parse_float(t, t + 2, &v, &next));
    assert_true(v == 12.0f && next == t + 2);
    /* a very long number (arbitrary digit count) */
    static char longnum[5000];
    memset(longnum, '3', sizeof longnum - 1);
    longnum[1] = '.';
    check_parse(longnum);
}

static void test_parse_ignores_locale(void **state)
{
    (void)state;
    const char *names[] = {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "C.UTF-8"};
    const char *used = NULL;
    for (size_t i = 0; i < 4 && !used; i++)
        if (setlocale(LC_NUMERIC, names[i]))
            used = names[i];
    float v;
    const char *next;
    const char *t = "1.5";
    assert_true(geo_parse_float(t, t + 3, &v, &next));
    assert_true(v == 1.5f && next == t + 3);
    t = "1,5";
    assert_true(geo_parse_float(t, t + 3, &v, &next));
    assert_true(v == 1.0f && next == t + 1);
    char buf[GEO_FLOAT_TEXT_MAX];
    geo_format_float(buf, 0.25f);
    assert_string_equal(buf, "0.25");
    /* the slow path too */
    t = "1.00000005960464477539062500001";
    assert_true(geo_parse_float(t, t + strlen(t), &v, &next));
    assert_true(next == t + strlen(t));
    setlocale(LC_NUMERIC, "C");
    print_message("numeric locale during the test: %s\n", used ? used : "(none available besides C)");
}

/* Significant digits of a formatted number (no sign, point, exponent,
 * leading or trailing zeros). */
static int significant_digits(const char *s)
{
    char digits[32];
    int n = 0;
    for (const char *p = s; *p && *p != 'e'; p++)
        if (*p >= '0' && *p <= '9')
            digits[n++] = *p;
    int first = 0, last = n - 1;
    while (first < n && digits[first] == '0')
        first++;
    while (last >= first && digits[last] == '0')
        last--;
    return last >= first ? last - first + 1 : 1;
}

static void check_format(float f, bool check_shortest)
{
    char buf[GEO_FLOAT_TEXT_MAX];
    int len = geo_format_float(buf, f);
    assert_int_equal(len, (int)strlen(buf));
    assert_true(len < GEO_FLOAT_TEXT_MAX);
    float back = strtof_l(buf, NULL, c_locale());
    if (!same_float(back, f))
        fail_msg("%a formatted as '%s' reads back as %a", (double)f, buf, (double)back);
    float ours;
    const char *next;
    if (!geo_parse_float(buf, buf + len, &ours, &next) || !same_float(ours, f) || next != buf + len)
        fail_msg("'%s' does not parse back to %a", buf, (double)f);
    if (check_shortest) {
        /* no correctly rounded shorter significand reads back as f */
        int digits = significant_digits(buf);
        for (int p = 1; p < digits; p++) {
            char shorter[48];
            snprintf(shorter, sizeof shorter, "%.*e", p - 1, (double)f);
            if (same_float(strtof_l(shorter, NULL, c_locale()), f))
                fail_msg("%a: '%s' has %d digits but '%s' also reads back", (double)f, buf, digits, shorter);
        }
    }
}

static void test_format_round_trip(void **state)
{
    (void)state;
    uint64_t rng = 4242;
    long count = 2000000 / SCALE;
    for (long i = 0; i < count; i++) {
        uint32_t bits = (uint32_t)next_random(&rng);
        float f;
        memcpy(&f, &bits, 4);
        if (!isfinite(f))
            continue;
        check_format(f, i % 16 == 0);
    }
    /* every power of two, and their neighbours (the asymmetric intervals) */
    for (int e = -149; e <= 127; e++) {
        float f = ldexpf(1.0f, e);
        check_format(f, true);
        check_format(nextafterf(f, 0), true);
        check_format(nextafterf(f, INFINITY), true);
    }
    /* small integers and short decimals come out as written */
    char buf[GEO_FLOAT_TEXT_MAX];
    struct {
        float value;
        const char *text;
    } exact[] = {{0.0f, "0"}, {-0.0f, "-0"}, {1.0f, "1"}, {-2.5f, "-2.5"}, {0.1f, "0.1"}, {100.0f, "100"},
                 {1e6f, "1e6"}, {123456.0f, "123456"}, {0.001f, "0.001"}, {1e-5f, "1e-5"}, {1.5e-7f, "1.5e-7"},
                 {3.4028235e38f, "3.4028235e38"}, {1e-45f, "1e-45"}, {0.3f, "0.3"}, {16777216.0f, "16777216"},
                 {-52.9283f, "-52.9283"}, {0.827451f, "0.827451"}};
    for (size_t i = 0; i < sizeof exact / sizeof exact[0]; i++) {
        geo_format_float(buf, exact[i].value);
        assert_string_equal(buf, exact[i].text);
    }
}

/* The checked integer parse: every digit string either is its value or is
 * reported as overflowing, never wrapped modulo 2^64. */
static void test_parse_integers(void **state)
{
    (void)state;
    static const struct {
        const char *text;
        geo_int_result u, s;
        uint64_t uv;
        int64_t sv;
    } cases[] = {
        {"0", GEO_INT_OK, GEO_INT_OK, 0, 0},
        {"+7", GEO_INT_OK, GEO_INT_OK, 7, 7},
        {"-7", GEO_INT_MALFORMED, GEO_INT_OK, 0, -7},
        {"0018", GEO_INT_OK, GEO_INT_OK, 18, 18},
        {"9223372036854775807", GEO_INT_OK, GEO_INT_OK, INT64_MAX, INT64_MAX},
        {"9223372036854775808", GEO_INT_OK, GEO_INT_OVERFLOW, UINT64_C(9223372036854775808), 0},
        {"-9223372036854775808", GEO_INT_MALFORMED, GEO_INT_OK, 0, INT64_MIN},
        {"-9223372036854775809", GEO_INT_MALFORMED, GEO_INT_OVERFLOW, 0, 0},
        {"18446744073709551615", GEO_INT_OK, GEO_INT_OVERFLOW, UINT64_MAX, 0},
        {"18446744073709551616", GEO_INT_OVERFLOW, GEO_INT_OVERFLOW, 0, 0},
        {"18446744073709551619", GEO_INT_OVERFLOW, GEO_INT_OVERFLOW, 0, 0},
        {"99999999999999999999999999", GEO_INT_OVERFLOW, GEO_INT_OVERFLOW, 0, 0},
        {"", GEO_INT_MALFORMED, GEO_INT_MALFORMED, 0, 0},
        {"+", GEO_INT_MALFORMED, GEO_INT_MALFORMED, 0, 0},
        {"-+1", GEO_INT_MALFORMED, GEO_INT_MALFORMED, 0, 0},
        {"x1", GEO_INT_MALFORMED, GEO_INT_MALFORMED, 0, 0},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *t = cases[i].text, *end = t + strlen(t), *next;
        uint64_t u = 12345;
        int64_t v = 12345;
        geo_int_result r = geo_parse_uint64(t, end, &u, &next);
        if (r != cases[i].u || (r == GEO_INT_OK && (u != cases[i].uv || next != end)))
            fail_msg("uint64 '%s': result %d value %llu", t, (int)r, (unsigned long long)u);
        if (r == GEO_INT_OVERFLOW && next != end)
            fail_msg("uint64 '%s': overflow stops before the end of the number", t);
        r = geo_parse_int64(t, end, &v, &next);
        if (r != cases[i].s || (r == GEO_INT_OK && (v != cases[i].sv || next != end)))
            fail_msg("int64 '%s': result %d value %lld", t, (int)r, (long long)v);
    }
    /* the end pointer bounds the scan, and a non-digit ends the number */
    const char *t = "123456", *next;
    uint64_t u;
    assert_int_equal(geo_parse_uint64(t, t + 3, &u, &next), GEO_INT_OK);
    assert_int_equal(u, 123);
    assert_ptr_equal(next, t + 3);
    t = "42/7";
    assert_int_equal(geo_parse_uint64(t, t + 4, &u, &next), GEO_INT_OK);
    assert_int_equal(u, 42);
    assert_ptr_equal(next, t + 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_edge_cases),
        cmocka_unit_test(test_parse_random_decimals),
        cmocka_unit_test(test_parse_halfway_cases),
        cmocka_unit_test(test_parse_ignores_locale),
        cmocka_unit_test(test_format_round_trip),
        cmocka_unit_test(test_parse_integers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
