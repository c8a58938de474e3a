/* O_TMPFILE and linkat's /proc/self/fd form are Linux interfaces. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "internal/error.h"
#include "internal/output.h"

static void tell(const geo_output *out, const char *name)
{
    if (out->hook)
        out->hook(out->hook_user, name);
}

/* Directory part of `path` ("." when it has none) into `buf`. */
static const char *directory_of(const char *path, char *buf, size_t size)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        return ".";
    size_t n = slash == path ? 1 : (size_t)(slash - path);
    if (n >= size)
        return NULL;
    memcpy(buf, path, n);
    buf[n] = '\0';
    return buf;
}

/* An unnamed file in the target's directory, or -1 when the system or file
 * system cannot make one (the caller falls back to mkstemp). */
static int open_unnamed(const char *path)
{
#ifdef O_TMPFILE
    char buf[4096];
    const char *dir = directory_of(path, buf, sizeof buf);
    if (!dir)
        return -1;
    return open(dir, O_TMPFILE | O_WRONLY | O_CLOEXEC, 0600);
#else
    (void)path;
    return -1;
#endif
}

geo_status geo_output_open(geo_output *out, const char *path)
{
    return geo_output_open_hooked(out, path, NULL, NULL);
}

geo_status geo_output_open_hooked(geo_output *out, const char *path, geo_temp_file_hook hook, void *user)
{
    memset(out, 0, sizeof *out);
    out->hook = hook;
    out->hook_user = user;
    if (strcmp(path, "-") == 0) {
        out->file = stdout;
        return GEO_OK;
    }
    size_t len = strlen(path);
    out->final_path = malloc(len + 1);
    out->temp_path = malloc(len + 16);
    if (!out->final_path || !out->temp_path) {
        free(out->final_path);
        free(out->temp_path);
        memset(out, 0, sizeof *out);
        return geo_fail_oom();
    }
    memcpy(out->final_path, path, len + 1);
    /* Same directory as the target so rename() stays on one file system. */
    memcpy(out->temp_path, path, len);
    memcpy(out->temp_path + len, ".tmp.XXXXXX", 12);
    int fd = open_unnamed(path);
    out->unnamed = fd >= 0;
    if (fd < 0) {
        fd = mkstemp(out->temp_path);
        if (fd >= 0)
            tell(out, out->temp_path);
    }
    if (fd < 0) {
        int err = errno;
        free(out->final_path);
        free(out->temp_path);
        memset(out, 0, sizeof *out);
        return geo_fail(GEO_ERR_IO, "%s: cannot create: %s", path, strerror(err));
    }
    /* The temp file is 0600; give it the target's mode, or the usual 0644. */
    struct stat st;
    fchmod(fd, stat(path, &st) == 0 ? (st.st_mode & 07777) : 0644);
    out->file = fdopen(fd, "wb");
    if (!out->file) {
        int err = errno;
        close(fd);
        if (!out->unnamed) {
            unlink(out->temp_path);
            tell(out, NULL);
        }
        free(out->final_path);
        free(out->temp_path);
        memset(out, 0, sizeof *out);
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", path, strerror(err));
    }
    return GEO_OK;
}

/* Gives the unnamed file the name temp_path (a fresh one if that is taken). */
static int link_unnamed(geo_output *out)
{
    char proc[64];
    snprintf(proc, sizeof proc, "/proc/self/fd/%d", fileno(out->file));
    size_t len = strlen(out->final_path);
    for (unsigned attempt = 0; attempt < 100; attempt++) {
        snprintf(out->temp_path + len, 16, ".tmp.%05u%03u", (unsigned)getpid() % 100000u, attempt);
        tell(out, out->temp_path); /* before linkat: a signal right after it must know the name */
        if (linkat(AT_FDCWD, proc, AT_FDCWD, out->temp_path, AT_SYMLINK_FOLLOW) == 0)
            return 0;
        if (errno != EEXIST)
            break;
    }
    int err = errno;
    tell(out, NULL);
    return err;
}

/* Makes the rename itself durable. */
static void sync_directory(const char *path)
{
    char buf[4096];
    const char *dir = directory_of(path, buf, sizeof buf);
    int fd = dir ? open(dir, O_RDONLY | O_CLOEXEC) : -1;
    if (fd >= 0) {
        fsync(fd);
        close(fd);
    }
}

geo_status geo_output_commit(geo_output *out)
{
    const char *name = out->final_path ? out->final_path : "<stdout>";
    int failed = ferror(out->file);
    int err = failed ? EIO : 0;
    if (fflush(out->file) != 0 && !failed) {
        failed = 1;
        err = errno;
    }
    if (out->temp_path) {
        if (!failed && fsync(fileno(out->file)) != 0 && errno != EINVAL) {
            failed = 1;
            err = errno;
        }
        bool named = !out->unnamed;
        if (!failed && out->unnamed) {
            err = link_unnamed(out);
            failed = err != 0;
            named = !failed;
        }
        if (fclose(out->file) != 0 && !failed) {
            failed = 1;
            err = errno;
        }
        if (!failed && rename(out->temp_path, out->final_path) != 0) {
            failed = 1;
            err = errno;
        }
        if (failed && named)
            unlink(out->temp_path);
        if (named)
            tell(out, NULL);
        if (!failed)
            sync_directory(out->final_path);
        free(out->temp_path);
    }
    geo_status status = GEO_OK;
    if (failed)
        status = geo_fail(GEO_ERR_IO, "%s: write failed: %s", name, strerror(err));
    free(out->final_path);
    memset(out, 0, sizeof *out);
    return status;
}

void geo_output_abort(geo_output *out)
{
    if (out->temp_path) {
        fclose(out->file);
        if (!out->unnamed) {
            unlink(out->temp_path);
            tell(out, NULL);
        }
        free(out->temp_path);
    } else if (out->file) {
        fflush(out->file);
    }
    free(out->final_path);
    memset(out, 0, sizeof *out);
}
