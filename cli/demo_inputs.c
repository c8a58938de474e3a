/* Finding `geo demo`'s inputs (see demo_inputs.h). */
#define _POSIX_C_SOURCE 200809L
#include "demo_inputs.h"

#include "cli.h"

#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>

/* Inputs are small assets and Debian sample meshes; anything this big is not one. */
#define INPUT_SIZE_MAX ((size_t)1 << 30)

/* dst = a b c, cut to fit (labels and names: a cut one still says enough). */
static void join(char *dst, size_t size, const char *a, const char *b, const char *c)
{
    const char *parts[3] = {a, b, c};
    size_t n = 0;
    for (int i = 0; i < 3; i++)
        for (const char *p = parts[i]; p && *p && n + 1 < size; p++)
            dst[n++] = *p;
    dst[n] = '\0';
}

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

/* Reads a whole regular file; false (errno set) when it is not there or unreadable. */
static bool read_file(const char *path, cli_demo_input *in)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return false;
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap + 1);
    bool ok = buf != NULL;
    while (ok) {
        if (n == cap) {
            char *grown = cap < INPUT_SIZE_MAX ? realloc(buf, 2 * cap + 1) : NULL;
            if (!grown) {
                ok = false;
                break;
            }
            buf = grown;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0)
            break;
    }
    ok = ok && !ferror(f);
    fclose(f);
    if (!ok) {
        free(buf);
        return false;
    }
    buf[n] = '\0';
    in->data = buf;
    in->size = n;
    return true;
}

/* Cuts the last component off a directory path; false at the root. */
static bool parent_dir(char *dir)
{
    char *slash = strrchr(dir, '/');
    if (!slash || slash == dir)
        return false;
    *slash = '\0';
    return true;
}

/* The project's data/: two levels above the executable in a build tree
 * (build/cli/geo), share/libgeo beside an installed bin/geo, then the
 * source and install directories the build was configured with. */
static bool load_asset(const char *asset, cli_demo_input *in)
{
    char tree[4096], prefix[4096], path[8192];
    bool have_prefix = cli_executable_dir(prefix, sizeof prefix) && parent_dir(prefix);
    memcpy(tree, prefix, sizeof tree);
    bool have_tree = have_prefix && parent_dir(tree);
    struct {
        const char *dir, *sub;
        bool installed;
    } roots[] = {
        {have_tree ? tree : NULL, "/data", false},
        {have_prefix ? prefix : NULL, "/share/libgeo", true},
#ifdef GEO_SOURCE_DATA_DIR
        {GEO_SOURCE_DATA_DIR, "", false},
#endif
#ifdef GEO_INSTALL_DATA_DIR
        {GEO_INSTALL_DATA_DIR, "", true},
#endif
    };
    for (size_t i = 0; i < sizeof roots / sizeof roots[0]; i++) {
        if (!roots[i].dir)
            continue;
        snprintf(path, sizeof path, "%s%s/%s", roots[i].dir, roots[i].sub, asset);
        if (!read_file(path, in))
            continue;
        /* a source tree's data/ is named as the README names it, so the log
         * reads the same wherever the checkout is; an installed copy by its path */
        if (roots[i].installed)
            join(in->origin, sizeof in->origin, path, NULL, NULL);
        else
            join(in->origin, sizeof in->origin, "data/", asset, NULL);
        return true;
    }
    return false;
}

/* A ustar header's octal number (or GNU base-256 for big sizes). */
static uint64_t tar_number(const unsigned char *field, size_t width)
{
    uint64_t v = 0;
    if (field[0] & 0x80) {
        for (size_t i = 1; i < width; i++)
            v = (v << 8) | field[i];
        return v;
    }
    for (size_t i = 0; i < width && field[i]; i++)
        if (field[i] >= '0' && field[i] <= '7')
            v = (v << 3) | (uint64_t)(field[i] - '0');
    return v;
}

static bool tar_checksum_ok(const unsigned char h[512])
{
    uint64_t sum = 0;
    for (int i = 0; i < 512; i++)
        sum += (i >= 148 && i < 156) ? ' ' : h[i];
    return sum == tar_number(h + 148, 8);
}

/* Reads `size` bytes into buf, or skips them when buf is NULL; then the padding to 512. */
static bool tar_take(gzFile g, char *buf, uint64_t size)
{
    for (uint64_t left = size; buf && left > 0;) {
        unsigned chunk = left > (1u << 30) ? 1u << 30 : (unsigned)left;
        if (gzread(g, buf, chunk) != (int)chunk)
            return false;
        buf += chunk;
        left -= chunk;
    }
    char scratch[1 << 14];
    for (uint64_t left = ((size + 511) & ~(uint64_t)511) - (buf ? size : 0); left > 0;) {
        unsigned chunk = left > sizeof scratch ? (unsigned)sizeof scratch : (unsigned)left;
        if (gzread(g, scratch, chunk) != (int)chunk)
            return false;
        left -= chunk;
    }
    return true;
}

/* The path a pax extended header ("LEN path=VALUE\n" records) gives, if any. */
static void pax_path(const char *data, size_t size, char *out, size_t out_size)
{
    for (size_t at = 0; at < size;) {
        char *end;
        unsigned long len = strtoul(data + at, &end, 10);
        if (len == 0 || at + len > size)
            return;
        const char *key = end + 1, *rec_end = data + at + len - 1; /* at the record's '\n' */
        if (key < rec_end && strncmp(key, "path=", 5) == 0 && (size_t)(rec_end - key - 5) < out_size) {
            memcpy(out, key + 5, (size_t)(rec_end - key - 5));
            out[rec_end - key - 5] = '\0';
        }
        at += len;
    }
}

/* Streams a .tar.gz to one member and reads it (zlib and a small ustar walk:
 * no tar program, no temporary file). */
static bool load_tar_member(const char *archive, const char *member, cli_demo_input *in)
{
    gzFile g = gzopen(archive, "rb");
    if (!g)
        return false;
    gzbuffer(g, 1 << 17);
    unsigned char h[512];
    char long_name[4096] = "", name[4096];
    bool found = false;
    while (!found && gzread(g, h, sizeof h) == (int)sizeof h) {
        if (h[0] == '\0' || !tar_checksum_ok(h))
            break; /* the end-of-archive blocks, or not a tar */
        uint64_t size = tar_number(h + 124, 12);
        char type = (char)h[156];
        if (type == 'L' || type == 'x') { /* GNU long name / pax header: names the next member */
            if (size >= sizeof long_name * 4)
                break;
            char *text = malloc(size + 1);
            if (!text || !tar_take(g, text, size)) {
                free(text);
                break;
            }
            text[size] = '\0';
            if (type == 'L')
                join(long_name, sizeof long_name, text, NULL, NULL);
            else
                pax_path(text, size, long_name, sizeof long_name);
            free(text);
            continue;
        }
        if (long_name[0]) {
            join(name, sizeof name, long_name, NULL, NULL);
        } else {
            /* POSIX ustar ("ustar\0") has a name prefix; GNU's "ustar  " keeps times there */
            const char *prefix = memcmp(h + 257, "ustar", 6) == 0 ? (const char *)h + 345 : "";
            snprintf(name, sizeof name, "%.*s%s%.*s", (int)strnlen(prefix, 155), prefix, prefix[0] ? "/" : "",
                     (int)strnlen((const char *)h, 100), (const char *)h);
        }
        long_name[0] = '\0';
        const char *plain = strncmp(name, "./", 2) == 0 ? name + 2 : name;
        if ((type == '0' || type == '\0') && strcmp(plain, member) == 0) {
            if (size > INPUT_SIZE_MAX)
                break;
            char *data = malloc(size + 1);
            if (!data || !tar_take(g, data, size)) {
                free(data);
                break;
            }
            data[size] = '\0';
            in->data = data;
            in->size = (size_t)size;
            found = true;
        } else if (!tar_take(g, NULL, size)) {
            break;
        }
    }
    gzclose(g);
    return found;
}

static bool load_shared(const char *rel, cli_demo_input *in)
{
    const char *env = getenv("GEO_SHARED_DATA");
    const char *roots[] = {env && env[0] ? env : NULL, "../shared/data", "../../shared/data"};
    char path[8192];
    for (size_t i = 0; i < sizeof roots / sizeof roots[0]; i++) {
        if (!roots[i])
            continue;
        snprintf(path, sizeof path, "%s/%s", roots[i], rel);
        if (read_file(path, in)) {
            join(in->origin, sizeof in->origin, i == 0 ? "GEO_SHARED_DATA: " : roots[i], i == 0 ? rel : ": ", i == 0 ? NULL : rel);
            return true;
        }
    }
    return false;
}

bool cli_demo_input_load(const cli_demo_want *want, const char *outputs, FILE *log, cli_demo_input *in)
{
    memset(in, 0, sizeof *in);
    const char *name = NULL;
    const char *env = want->archive_env ? getenv(want->archive_env) : NULL;
    const char *archive = env && env[0] ? env : want->archive;
    if (want->asset && load_asset(want->asset, in)) {
        name = want->asset;
    } else if (want->package && want->file &&
               (archive ? load_tar_member(archive, want->file, in) : read_file(want->file, in))) {
        name = want->file;
        join(in->origin, sizeof in->origin, want->package, ": ", base_name(want->file));
    } else if (want->shared && load_shared(want->shared, in)) {
        name = want->shared;
    }
    if (name) {
        join(in->name, sizeof in->name, base_name(name), NULL, NULL);
        return true;
    }

    /* Not found anywhere: no stand-in, a message that names what is missing and where it was looked for. */
    char looked[2048] = "";
    size_t n = 0;
    if (want->asset)
        n += (size_t)snprintf(looked + n, sizeof looked - n, "data/%s (beside the executable and in share/libgeo)",
                              want->asset);
    if (want->package && want->file && n < sizeof looked)
        n += (size_t)snprintf(looked + n, sizeof looked - n, "%s%s's %s%s%s", n ? ", " : "", want->package,
                              archive ? archive : want->file, archive ? ":" : "", archive ? want->file : "");
    if (want->shared && n < sizeof looked)
        snprintf(looked + n, sizeof looked - n, "%s$GEO_SHARED_DATA or ../shared/data: %s", n ? ", " : "",
                 want->shared);
    const char *hint = want->package ? " (scripts/setup installs the Debian data packages)" : "";
    fprintf(stderr, "geo demo: MISSING INPUT: %s not found in %s%s; %s not written\n", want->what, looked, hint,
            outputs);
    fprintf(log, "%s: MISSING INPUT: %s not found (see stderr), not written\n", outputs, want->what);
    errno = ENOENT;
    return false;
}

void cli_demo_input_free(cli_demo_input *in)
{
    free(in->data);
    in->data = NULL;
    in->size = 0;
}
