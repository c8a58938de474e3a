/* The memory limit every generator checks its estimate against before it
 * allocates, and the figures its refusal quotes. One wording everywhere, so
 * a user who meets the limit in `geo tessellate` recognises it in `geo pn`. */
#include <stdarg.h>
#include <stdio.h>

#include "geo/core.h"
#include "internal/memory_limit.h"

const char *geo_count_text(uint64_t count, char *buf, size_t size)
{
    if (count == UINT64_MAX) { /* a saturated estimate */
        snprintf(buf, size, "more than 1.8e19");
        return buf;
    }
    char digits[24];
    int n = snprintf(digits, sizeof digits, "%llu", (unsigned long long)count);
    size_t o = 0;
    for (int i = 0; i < n && o + 1 < size; i++) {
        if (i > 0 && (n - i) % 3 == 0 && o + 2 < size)
            buf[o++] = ',';
        buf[o++] = digits[i];
    }
    if (size)
        buf[o < size ? o : size - 1] = '\0';
    return buf;
}

const char *geo_bytes_text(uint64_t bytes, char *buf, size_t size)
{
    static const char *const units[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    if (bytes == UINT64_MAX) {
        snprintf(buf, size, "more than 16 EiB");
        return buf;
    }
    if (bytes < 1024) {
        snprintf(buf, size, "%llu bytes", (unsigned long long)bytes);
        return buf;
    }
    double v = (double)bytes / 1024.0;
    int u = 0;
    while (v >= 1024.0 && u < 5) {
        v /= 1024.0;
        u++;
    }
    snprintf(buf, size, v < 10.0 ? "%.1f %s" : "%.0f %s", v, units[u]);
    return buf;
}

geo_status geo_check_memory(uint64_t bytes, uint64_t limit, const char *format, ...)
{
    limit = geo_memory_limit_or_default(limit);
    if (bytes <= limit)
        return GEO_OK;
    char what[640], estimate[32], cap[32];
    va_list args;
    va_start(args, format);
    vsnprintf(what, sizeof what, format, args);
    va_end(args);
    /* the limit as it was given: whole MiB on the command line */
    if (limit % (1u << 20) == 0)
        snprintf(cap, sizeof cap, "%llu MiB", (unsigned long long)(limit >> 20));
    else
        geo_bytes_text(limit, cap, sizeof cap);
    return geo_fail(GEO_ERR_LIMIT, "%s (%s%s), over the memory limit of %s", what, bytes == UINT64_MAX ? "" : "~",
                    geo_bytes_text(bytes, estimate, sizeof estimate), cap);
}
