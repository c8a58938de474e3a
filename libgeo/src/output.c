#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "internal/error.h"
#include "internal/output.h"

geo_status geo_output_open(geo_output *out, const char *path)
{
    memset(out, 0, sizeof *out);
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
        return geo_fail_oom();
    }
    memcpy(out->final_path, path, len + 1);
    /* Same directory as the target so rename() stays on one file system. */
    memcpy(out->temp_path, path, len);
    memcpy(out->temp_path + len, ".tmp.XXXXXX", 12);
    int fd = mkstemp(out->temp_path);
    if (fd < 0) {
        int err = errno;
        free(out->final_path);
        free(out->temp_path);
        memset(out, 0, sizeof *out);
        return geo_fail(GEO_ERR_IO, "%s: cannot create: %s", path, strerror(err));
    }
    /* mkstemp makes the file 0600; give it the target's mode, or the usual 0644. */
    struct stat st;
    fchmod(fd, stat(path, &st) == 0 ? (st.st_mode & 07777) : 0644);
    out->file = fdopen(fd, "wb");
    if (!out->file) {
        int err = errno;
        close(fd);
        unlink(out->temp_path);
        free(out->final_path);
        free(out->temp_path);
        memset(out, 0, sizeof *out);
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", path, strerror(err));
    }
    return GEO_OK;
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
        if (fclose(out->file) != 0 && !failed) {
            failed = 1;
            err = errno;
        }
        if (!failed && rename(out->temp_path, out->final_path) != 0) {
            failed = 1;
            err = errno;
        }
        if (failed)
            unlink(out->temp_path);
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
        unlink(out->temp_path);
        free(out->temp_path);
    } else if (out->file) {
        fflush(out->file);
    }
    free(out->final_path);
    memset(out, 0, sizeof *out);
}
