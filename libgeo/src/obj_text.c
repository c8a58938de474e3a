/* The text layer of internal/obj_text.h: the cold scanner paths, messages,
 * copies, number lists, and the writer buffer's flush. */
#include <stdarg.h>

#include "internal/growable.h"
#include "internal/obj_text.h"

/* ---- scanning ------------------------------------------------------------ */

const char *geo_obj_skip_blanks_slow(const char *p, uint64_t *line)
{
    for (;;) {
        while (is_space(*p))
            p++;
        if (p[0] == '\\' && is_eol(p[1])) {
            p += 1 + eol_length(p + 1);
            ++*line;
            continue;
        }
        return p;
    }
}

const char *geo_obj_skip_to_eol(const char *p, uint64_t *line)
{
    for (;;) {
        while (!is_eol(*p))
            p++;
        if (p[-1] == '\\') {
            p += eol_length(p);
            ++*line;
            continue;
        }
        return p;
    }
}

const char *geo_obj_token_text(const char *p, char *buf, size_t size)
{
    size_t n = 0;
    while (n + 1 < size && !is_space(p[n]) && !is_eol(p[n]) && p[n] != '\0') {
        unsigned char c = (unsigned char)p[n];
        buf[n] = (c < 32 || c == 127) ? '?' : (char)c;
        n++;
    }
    buf[n] = '\0';
    return buf;
}

geo_status geo_obj_read_rest(const char **pp, uint64_t *line, text_buffer *t)
{
    const char *p = skip_blanks(*pp, line);
    t->size = 0;
    for (;;) {
        const char *start = p;
        while (!is_eol(*p) && !(p[0] == '\\' && is_eol(p[1])))
            p++;
        size_t n = (size_t)(p - start);
        if (!geo_grow(t->allocator, (void **)&t->data, &t->capacity, t->size + n + 2, 1, 64))
            return geo_fail_oom();
        memcpy(t->data + t->size, start, n);
        t->size += n;
        if (*p == '\\') {
            p += 1 + eol_length(p + 1);
            ++*line;
            t->data[t->size++] = ' ';
            continue;
        }
        break;
    }
    while (t->size > 0 && is_space(t->data[t->size - 1]))
        t->size--;
    t->data[t->size] = '\0';
    *pp = p;
    return GEO_OK;
}

void geo_obj_warn(geo_read_stats *stats, const char *format, ...)
{
    if (stats->warning_count < GEO_MAX_WARNINGS) {
        va_list ap;
        va_start(ap, format);
        vsnprintf(stats->warnings[stats->warning_count], sizeof stats->warnings[0], format, ap);
        va_end(ap);
    }
    stats->warning_count++;
}

int geo_obj_parse_floats(const char **pp, const char *end, uint64_t *line, const char *name, float *vals, int max)
{
    const char *p = *pp;
    int n = 0;
    for (;;) {
        p = skip_blanks(p, line);
        if (is_eol(*p))
            break;
        const char *q;
        char tok[40];
        if (n == max) {
            geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: too many numbers (at most %d) at '%s'", name,
                     (unsigned long long)*line, max, geo_obj_token_text(p, tok, sizeof tok));
            return -1;
        }
        if (!geo_parse_float_inline(p, end, &vals[n], &q) || !ends_token(*q)) {
            const char *t = geo_obj_token_text(p, tok, sizeof tok);
            const char *s = t + (*t == '-' || *t == '+');
            bool nonfinite = (s[0] | 0x20) == 'n' || (s[0] | 0x20) == 'i';
            double wide;
            const char *wq;
            bool too_large = geo_parse_double(p, end, &wide, &wq) && ends_token(*wq);
            geo_fail(GEO_ERR_INVALID_DATA, "%s:%llu: %s '%s'", name, (unsigned long long)*line,
                     nonfinite ? "non-finite number" : too_large ? "number out of float range" : "malformed number",
                     t);
            return -1;
        }
        p = q;
        n++;
    }
    *pp = p;
    return n;
}

/* ---- writing --------------------------------------------------------------- */

void geo_obj_flush(obj_writer *w)
{
    if (w->len && !w->failed && fwrite(w->buf, 1, w->len, w->out) != w->len)
        w->failed = true;
    w->len = 0;
}

void geo_obj_put_text(obj_writer *w, const char *text)
{
    size_t n = strlen(text);
    while (n) {
        reserve_out(w, 1);
        size_t room = WRITE_CHUNK + WRITE_SLACK - 64 - w->len;
        size_t k = n < room ? n : room;
        memcpy(w->buf + w->len, text, k);
        w->len += k;
        text += k;
        n -= k;
    }
}

bool geo_obj_token_is_plain(const char *s, size_t n)
{
    if (n == 0 || n > 24)
        return false;
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)s[i];
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
              c == ',' || c == '+' || c == '-'))
            return false;
    }
    return true;
}
