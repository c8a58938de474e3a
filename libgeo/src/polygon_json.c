/* Polygon rings from JSON text (the earcut fixture format): an array of
 * rings, each an array of [x, y] points, the first ring the outline and the
 * rest its holes. See geo_polygon2d_parse_json in geo/polygon.h. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "geo/polygon.h"
#include "internal/error.h"
#include "internal/float_text.h"
#include "internal/polygon.h"

typedef struct json_cursor {
    const char *p, *end, *start;
    const char *name;
} json_cursor;

/* "line:column" of the cursor (both from 1, the column in bytes), for
 * messages; only computed on the way to an error. */
typedef struct json_where {
    char text[48];
} json_where;

static json_where json_at(const json_cursor *c)
{
    unsigned long line = 1, column = 1;
    for (const char *q = c->start; q < c->p; q++) {
        column++;
        if (*q == '\n')
            line++, column = 1;
    }
    json_where w;
    snprintf(w.text, sizeof w.text, "%lu:%lu", line, column);
    return w;
}

static void json_skip(json_cursor *c)
{
    while (c->p < c->end && (*c->p == ' ' || *c->p == '\t' || *c->p == '\n' || *c->p == '\r'))
        c->p++;
}

static bool json_peek(json_cursor *c, char ch)
{
    json_skip(c);
    return c->p < c->end && *c->p == ch;
}

static geo_status json_expect(json_cursor *c, char ch, const char *what)
{
    json_skip(c);
    if (c->p >= c->end || *c->p != ch)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%s: expected '%c' (%s)", c->name, json_at(c).text, ch, what);
    c->p++;
    return GEO_OK;
}

/* Opens an array: takes its '[' and, when the array is empty, its ']' too. */
static geo_status json_array_begin(json_cursor *c, const char *what, bool *more)
{
    geo_status s = json_expect(c, '[', what);
    *more = !s && !json_peek(c, ']');
    if (!s && !*more)
        c->p++;
    return s;
}

/* After an element: takes the ',' before the next one, or else the closing ']'. */
static geo_status json_array_next(json_cursor *c, const char *end_what, bool *more)
{
    *more = json_peek(c, ',');
    if (!*more)
        return json_expect(c, ']', end_what);
    c->p++;
    return GEO_OK;
}

/* A point [x, y]; coordinates past the second are read and ignored. */
static geo_status json_point(json_cursor *c, double v[2])
{
    geo_status s = json_expect(c, '[', "a point [x, y]");
    if (s)
        return s;
    v[0] = v[1] = 0;
    int k = 0;
    for (bool more = true; more; k++) {
        json_skip(c);
        double value;
        const char *next;
        if (!geo_parse_double(c->p, c->end, &value, &next))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%s: expected a finite number", c->name, json_at(c).text);
        /* a finite double can still be past what a triangulation can take:
         * its points become float mesh positions, and 1e308 is inf there
         * (then an error that no longer knows the line) */
        if (k < 2 && !(fabs(value) <= FLT_MAX))
            return geo_fail(GEO_ERR_INVALID_DATA, "%s:%s: coordinate %.17g is out of range (at most %g in size)",
                            c->name, json_at(c).text, value, (double)FLT_MAX);
        c->p = next;
        if (k < 2)
            v[k] = value;
        if ((s = json_array_next(c, "end of point", &more)))
            return s;
    }
    if (k < 2)
        return geo_fail(GEO_ERR_INVALID_DATA, "%s:%s: a point needs two coordinates", c->name, json_at(c).text);
    return GEO_OK;
}

geo_status geo_polygon2d_parse_json(const char *text, size_t size, const char *name, double **xy_out,
                                    uint32_t **offsets_out, uint32_t *ring_count_out)
{
    json_cursor c = {text, text + size, text, name ? name : "polygon"};
    point_list pts = {0};
    index_list offsets = {0};
    geo_status s;
    *xy_out = NULL;
    *offsets_out = NULL;
    *ring_count_out = 0;
    if (!list_push(&offsets, 0))
        return geo_fail_oom();
    bool more_rings, more_points;
    if ((s = json_array_begin(&c, "an array of rings", &more_rings)))
        goto fail;
    while (more_rings) {
        if ((s = json_array_begin(&c, "a ring: an array of [x, y] points", &more_points)))
            goto fail;
        while (more_points) {
            double v[2];
            if ((s = json_point(&c, v)))
                goto fail;
            if (pts.n >= UINT32_MAX / 2) {
                s = geo_fail(GEO_ERR_LIMIT, "%s: too many points", c.name);
                goto fail;
            }
            uint32_t idx;
            if (!points_push(&pts, v[0], v[1], &idx)) {
                s = geo_fail_oom();
                goto fail;
            }
            if ((s = json_array_next(&c, "end of ring", &more_points)))
                goto fail;
        }
        if (!list_push(&offsets, (uint32_t)pts.n)) {
            s = geo_fail_oom();
            goto fail;
        }
        if ((s = json_array_next(&c, "end of the ring list", &more_rings)))
            goto fail;
    }
    json_skip(&c);
    if (c.p != c.end) {
        s = geo_fail(GEO_ERR_INVALID_DATA, "%s:%s: unexpected text after the ring list", c.name, json_at(&c).text);
        goto fail;
    }
    if (!pts.xy && !(pts.xy = malloc(2 * sizeof(double)))) {
        s = geo_fail_oom();
        goto fail;
    }
    *xy_out = pts.xy;
    *offsets_out = offsets.v;
    *ring_count_out = (uint32_t)(offsets.n - 1);
    return GEO_OK;
fail:
    free(pts.xy);
    free(offsets.v);
    return s;
}
