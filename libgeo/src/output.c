/* O_TMPFILE and linkat's /proc/self/fd form are Linux interfaces; kill and
 * fstatat are POSIX. */
#define _GNU_SOURCE
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include "internal/alloc.h"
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

/* Temporary names: DIR/.BASE.geo-tmp-PID-N for the target DIR/BASE. Hidden,
 * in the target's directory (so rename stays on one file system), tied to
 * the target and to the writing process, so a stale one can be recognised. */
#define TEMP_TAG ".geo-tmp-"
#define TEMP_EXTRA 48 /* "/." + TEMP_TAG + pid + "-" + attempt + NUL, with room */

static const char *base_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

/* Characters of BASE kept in a temp name, so that it stays within NAME_MAX
 * (255) even for the longest target names. */
#define TEMP_BASE_MAX 200

static int temp_base_length(const char *base)
{
    size_t n = strlen(base);
    return (int)(n < TEMP_BASE_MAX ? n : TEMP_BASE_MAX);
}

static void temp_name(char *out, size_t size, const char *path, unsigned attempt)
{
    const char *base = base_of(path);
    snprintf(out, size, "%.*s.%.*s" TEMP_TAG "%ld-%u", (int)(base - path), path, temp_base_length(base), base,
             (long)getpid(), attempt);
}

/* Tests force the named fallback with GEO_OUTPUT_NAMED_TEMP=1; it is also the
 * way out on systems where O_TMPFILE or linkat through /proc misbehaves. */
static bool named_temp_forced(void)
{
    const char *v = getenv("GEO_OUTPUT_NAMED_TEMP");
    return v && v[0] && strcmp(v, "0") != 0;
}

/* A fresh named temp file for `path`. The hook learns each name before the
 * file exists, so a signal at any moment finds the name of anything created;
 * the pid in the name keeps another process's files out of reach. */
static int open_named(geo_output *out, const char *path, size_t size)
{
    for (unsigned attempt = 0; attempt < 1000; attempt++) {
        temp_name(out->temp_path, size, path, attempt);
        tell(out, out->temp_path);
        int fd = open(out->temp_path, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
        if (fd >= 0)
            return fd;
        int err = errno;
        tell(out, NULL);
        if (err != EEXIST) {
            errno = err;
            return -1;
        }
    }
    errno = EEXIST;
    return -1;
}

/* An unnamed file in the target's directory, or -1 when the system or file
 * system cannot make one (the caller falls back to a named file). */
static int open_unnamed(const char *path)
{
    if (named_temp_forced())
        return -1;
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

geo_status geo_output_open(geo_output *out, const char *path, const geo_allocator *allocator)
{
    return geo_output_open_hooked(out, path, allocator, NULL, NULL);
}

/* Frees the two paths (either may be NULL). */
static void free_paths(geo_output *out)
{
    if (out->final_path)
        geo_free(out->allocator, out->final_path, out->path_length + 1);
    if (out->temp_path)
        geo_free(out->allocator, out->temp_path, out->path_length + TEMP_EXTRA);
}

/* The file a chain of symbolic links at `path` ends in (the name itself
 * when it is no link), into `buf`: a write replaces that file and keeps the
 * links. A dangling link names the file to create. Only the last component
 * is followed here; the kernel resolves the directories. 0 or an errno. */
static int follow_links(const char *path, char *buf, size_t size)
{
    if (strlen(path) >= size)
        return ENAMETOOLONG;
    strcpy(buf, path);
    for (int depth = 0; depth < 40; depth++) {
        struct stat st;
        if (lstat(buf, &st) != 0 || !S_ISLNK(st.st_mode))
            return 0;
        char target[4096];
        ssize_t n = readlink(buf, target, sizeof target - 1);
        if (n < 0)
            return errno;
        target[n] = '\0';
        if (target[0] == '/') {
            if ((size_t)n >= size)
                return ENAMETOOLONG;
            memcpy(buf, target, (size_t)n + 1);
            continue;
        }
        /* relative to the link's own directory */
        const char *base = base_of(buf);
        size_t dir = (size_t)(base - buf);
        if (dir + (size_t)n >= size)
            return ENAMETOOLONG;
        memmove(buf + dir, target, (size_t)n + 1);
    }
    return ELOOP;
}

/* A Unix socket is written through by connecting to it (open() cannot). */
static int connect_socket(const char *path)
{
    struct sockaddr_un addr;
    memset(&addr, 0, sizeof addr);
    addr.sun_family = AF_UNIX;
    if (strlen(path) >= sizeof addr.sun_path) {
        errno = ENAMETOOLONG;
        return -1;
    }
    strcpy(addr.sun_path, path);
    int fd = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0)
        return -1;
    if (connect(fd, (const struct sockaddr *)&addr, sizeof addr) != 0) {
        int err = errno;
        close(fd);
        errno = err;
        return -1;
    }
    return fd;
}

/* An existing output that is not a regular file (a device, a FIFO, a
 * socket; a directory fails to open) is written through, never replaced:
 * replacing /dev/null by a file, or a pipe a reader waits on, destroys what
 * the user named. There is no temp file, so nothing to rename. */
static geo_status open_direct(geo_output *out, const char *path, const struct stat *st)
{
    int fd = S_ISSOCK(st->st_mode) ? connect_socket(path) : open(path, O_WRONLY | O_CLOEXEC | O_NOCTTY);
    if (fd < 0)
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    out->file = fdopen(fd, "wb");
    if (!out->file) {
        int err = errno;
        close(fd);
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", path, strerror(err));
    }
    out->direct = true;
    size_t len = strlen(path);
    out->final_path = geo_alloc(out->allocator, len + 1); /* for messages; NULL: "<output>" */
    if (out->final_path) {
        memcpy(out->final_path, path, len + 1);
        out->path_length = len;
    }
    return GEO_OK;
}

/* The mode a new file gets from open(…, 0666): 0666 & ~umask. The umask is
 * read from /proc (umask() can only be read by changing it, which would race
 * with other threads creating files); without /proc, 0644. */
static mode_t new_file_mode(void)
{
    mode_t mask = 022;
    FILE *f = fopen("/proc/self/status", "re");
    if (f) {
        char line[256];
        while (fgets(line, sizeof line, f))
            if (strncmp(line, "Umask:", 6) == 0) {
                mask = (mode_t)strtoul(line + 6, NULL, 8) & 0777;
                break;
            }
        fclose(f);
    }
    return 0666 & ~mask;
}

/* Gives the temp file (created 0600, so nobody else reads it half-written)
 * the mode and, where allowed, the owner the target will have: an existing
 * file's own, or a new file's 0666 & ~umask. Called before it gets its
 * final name. */
static void set_final_mode(int fd, const char *final_path)
{
    struct stat st;
    if (stat(final_path, &st) == 0 && S_ISREG(st.st_mode)) {
        if (st.st_uid != geteuid() || st.st_gid != getegid())
            (void)!fchown(fd, st.st_uid, st.st_gid); /* best effort: only root may give a file away */
        fchmod(fd, st.st_mode & 07777);             /* after fchown, which clears set-id bits */
    } else {
        fchmod(fd, new_file_mode());
    }
}

geo_status geo_output_open_hooked(geo_output *out, const char *path, const geo_allocator *allocator,
                                  geo_temp_file_hook hook, void *user)
{
    memset(out, 0, sizeof *out);
    out->allocator = allocator;
    out->hook = hook;
    out->hook_user = user;
    if (strcmp(path, "-") == 0) {
        out->file = stdout;
        return GEO_OK;
    }
    struct stat st;
    if (stat(path, &st) == 0 && !S_ISREG(st.st_mode))
        return open_direct(out, path, &st);
    char target[4096];
    int err = follow_links(path, target, sizeof target);
    if (err)
        return geo_fail(GEO_ERR_IO, "%s: cannot create: %s", path, strerror(err));
    size_t len = strlen(target);
    out->path_length = len;
    out->final_path = geo_alloc(allocator, len + 1);
    out->temp_path = geo_alloc(allocator, len + TEMP_EXTRA);
    if (!out->final_path || !out->temp_path) {
        free_paths(out);
        memset(out, 0, sizeof *out);
        return geo_fail_oom();
    }
    memcpy(out->final_path, target, len + 1);
    out->temp_path[0] = '\0';
    int fd = open_unnamed(target);
    out->unnamed = fd >= 0;
    if (fd < 0)
        fd = open_named(out, target, len + TEMP_EXTRA);
    if (fd < 0) {
        err = errno;
        free_paths(out);
        memset(out, 0, sizeof *out);
        return geo_fail(GEO_ERR_IO, "%s: cannot create: %s", path, strerror(err));
    }
    out->file = fdopen(fd, "wb");
    if (!out->file) {
        err = errno;
        close(fd);
        if (!out->unnamed) {
            unlink(out->temp_path);
            tell(out, NULL);
        }
        free_paths(out);
        memset(out, 0, sizeof *out);
        return geo_fail(GEO_ERR_IO, "%s: cannot open: %s", path, strerror(err));
    }
    return GEO_OK;
}

bool geo_output_is_file(const geo_output *out) { return out->temp_path != NULL; }

/* Gives the unnamed file the name temp_path (a fresh one if that is taken). */
static int link_unnamed(geo_output *out)
{
    char proc[64];
    snprintf(proc, sizeof proc, "/proc/self/fd/%d", fileno(out->file));
    size_t size = strlen(out->final_path) + TEMP_EXTRA;
    for (unsigned attempt = 0; attempt < 100; attempt++) {
        temp_name(out->temp_path, size, out->final_path, attempt);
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

/* Named temp files of `path` older than this whose process is gone are
 * leftovers of a killed write (SIGKILL, power loss) and are removed by the
 * next write of the same target that got as far as its rename. */
#define STALE_TEMP_SECONDS (15 * 60)

/* Removes DIR/.BASE.geo-tmp-PID-N files left by dead writers of `path`. Only
 * regular files of this user, of this exact target, untouched for
 * STALE_TEMP_SECONDS, whose PID is not a live process here: a live writer
 * (here or, by its recent mtime, on another host sharing the directory) is
 * never disturbed. Best effort: errors are ignored. */
static void remove_stale_temps(const char *path)
{
    char buf[4096];
    const char *dir = directory_of(path, buf, sizeof buf);
    const char *base = base_of(path);
    char prefix[512];
    int n = snprintf(prefix, sizeof prefix, ".%.*s" TEMP_TAG, temp_base_length(base), base);
    if (!dir || n <= 0 || (size_t)n >= sizeof prefix)
        return;
    DIR *d = opendir(dir);
    if (!d)
        return;
    int dfd = dirfd(d);
    time_t now = time(NULL);
    long self = (long)getpid();
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (strncmp(e->d_name, prefix, (size_t)n) != 0 || e->d_name[n] < '0' || e->d_name[n] > '9')
            continue;
        char *end;
        long pid = strtol(e->d_name + n, &end, 10);
        if (pid <= 0 || pid == self || *end != '-' || end[1] < '0' || end[1] > '9')
            continue;
        struct stat st;
        if (fstatat(dfd, e->d_name, &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISREG(st.st_mode) ||
            st.st_uid != geteuid() || now - st.st_mtime < STALE_TEMP_SECONDS)
            continue;
        if (kill((pid_t)pid, 0) == 0 || errno != ESRCH)
            continue; /* that process (or one reusing its pid) is alive */
        unlinkat(dfd, e->d_name, 0);
    }
    closedir(d);
}

geo_status geo_output_commit(geo_output *out)
{
    const char *name = out->final_path ? out->final_path : out->direct ? "<output>" : "<stdout>";
    int failed = ferror(out->file);
    int err = failed ? EIO : 0;
    if (fflush(out->file) != 0 && !failed) {
        failed = 1;
        err = errno;
    }
    if (out->direct) {
        if (fclose(out->file) != 0 && !failed) {
            failed = 1;
            err = errno;
        }
    } else if (out->temp_path) {
        if (!failed && fsync(fileno(out->file)) != 0 && errno != EINVAL) {
            failed = 1;
            err = errno;
        }
        if (!failed)
            set_final_mode(fileno(out->file), out->final_path);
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
        /* Before the rename, so that the time between it and the exit of a
         * CLI run (where a signal would report failure for a finished
         * write) stays as short as it was. */
        if (!failed)
            remove_stale_temps(out->final_path);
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
    }
    geo_status status = GEO_OK;
    if (failed)
        status = geo_fail(GEO_ERR_IO, "%s: write failed: %s", name, strerror(err));
    free_paths(out);
    memset(out, 0, sizeof *out);
    return status;
}

void geo_output_abort(geo_output *out)
{
    if (out->direct) {
        fclose(out->file);
    } else if (out->temp_path) {
        fclose(out->file);
        if (!out->unnamed) {
            unlink(out->temp_path);
            tell(out, NULL);
        }
    } else if (out->file) {
        fflush(out->file);
    }
    free_paths(out);
    memset(out, 0, sizeof *out);
}
