/* The journal of `geo batch`: one line per finished job, appended with
 * O_APPEND and made durable with fsync before the next job is counted, so a
 * batch killed at any instant (kill -9, a lost node) leaves a journal that
 * names exactly the jobs that finished. A job's identity is its line number
 * and the hash of its text: editing a line makes it a new job.
 *
 *   geo-batch-journal 1 /abs/path/of/JOBS
 *   ok LINE HASH SECONDS
 *   failed LINE HASH OUTCOME CODE
 *
 * A line cut short by a kill (no newline) is ignored, and the next record
 * starts on a line of its own. */
#define _XOPEN_SOURCE 700 /* realpath */
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "batch.h"
#include "cli.h"

static int key_cmp(const void *a, const void *b)
{
    const batch_key *x = a, *y = b;
    if (x->line != y->line)
        return x->line < y->line ? -1 : 1;
    return (x->hash > y->hash) - (x->hash < y->hash);
}

static bool write_all(int fd, const char *data, size_t n)
{
    while (n > 0) {
        ssize_t w = write(fd, data, n);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return false;
        data += w;
        n -= (size_t)w;
    }
    return true;
}

/* Reads what is there: the header's JOBS path and the jobs that succeeded. */
static int journal_load(batch_journal *j, const char *jobs_abs, bool *empty, bool *torn)
{
    FILE *f = fopen(j->path, "r");
    *empty = true;
    *torn = false;
    if (!f)
        return errno == ENOENT ? CLI_EXIT_OK : (fprintf(stderr, "geo batch: cannot read journal %s: %s\n", j->path,
                                                        strerror(errno)),
                                               CLI_EXIT_IO);
    char *line = NULL;
    size_t line_cap = 0, cap = 0;
    ssize_t len;
    unsigned number = 0;
    int rc = CLI_EXIT_OK;
    while ((len = getline(&line, &line_cap, f)) >= 0) {
        number++;
        *empty = false;
        if (len == 0 || line[len - 1] != '\n') {
            *torn = true; /* the record a kill cut short: that job did not count */
            break;
        }
        line[--len] = '\0';
        if (number == 1) {
            const char *magic = "geo-batch-journal 1 ";
            if (strncmp(line, magic, strlen(magic)) != 0) {
                fprintf(stderr, "geo batch: %s:1: not a geo batch journal\n", j->path);
                rc = CLI_EXIT_DATA;
                break;
            }
            if (strcmp(line + strlen(magic), jobs_abs) != 0) {
                fprintf(stderr,
                        "geo batch: %s: the journal of another job file (%s), not of %s: give another --journal\n",
                        j->path, line + strlen(magic), jobs_abs);
                rc = CLI_EXIT_DATA;
                break;
            }
            continue;
        }
        unsigned line_no;
        uint64_t hash;
        if (sscanf(line, "ok %u %" SCNx64, &line_no, &hash) == 2) {
            if (j->done_count == cap) {
                cap = cap ? 2 * cap : 256;
                batch_key *grown = realloc(j->done, cap * sizeof *grown);
                if (!grown) {
                    fprintf(stderr, "geo batch: out of memory\n");
                    rc = CLI_EXIT_DATA;
                    break;
                }
                j->done = grown;
            }
            j->done[j->done_count++] = (batch_key){line_no, hash};
        } else if (strncmp(line, "failed ", 7) != 0) {
            fprintf(stderr, "geo batch: %s:%u: not a journal record\n", j->path, number);
            rc = CLI_EXIT_DATA;
            break;
        }
    }
    free(line);
    fclose(f);
    if (j->done_count > 1)
        qsort(j->done, j->done_count, sizeof *j->done, key_cmp);
    return rc;
}

int batch_journal_open(batch_journal *j, const char *path, const char *jobs_path)
{
    *j = (batch_journal){.fd = -1, .path = path};
    char jobs_abs[PATH_MAX];
    if (!realpath(jobs_path, jobs_abs)) {
        fprintf(stderr, "geo batch: %s: %s\n", jobs_path, strerror(errno));
        return CLI_EXIT_IO;
    }
    bool empty, torn;
    int rc = journal_load(j, jobs_abs, &empty, &torn);
    if (rc)
        return rc;
    j->fd = open(path, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0666);
    if (j->fd < 0) {
        fprintf(stderr, "geo batch: cannot write journal %s: %s\n", path, strerror(errno));
        return CLI_EXIT_IO;
    }
    bool ok = true;
    if (empty) {
        char header[PATH_MAX + 32];
        int n = snprintf(header, sizeof header, "geo-batch-journal 1 %s\n", jobs_abs);
        ok = write_all(j->fd, header, (size_t)n);
    } else if (torn) {
        ok = write_all(j->fd, "\n", 1);
    }
    if (!ok || fsync(j->fd) != 0) {
        fprintf(stderr, "geo batch: cannot write journal %s: %s\n", path, strerror(errno));
        return CLI_EXIT_IO;
    }
    return CLI_EXIT_OK;
}

bool batch_journal_has(const batch_journal *j, const batch_job *job)
{
    if (!j->done_count)
        return false;
    batch_key key = {job->line, job->hash};
    return bsearch(&key, j->done, j->done_count, sizeof key, key_cmp) != NULL;
}

int batch_journal_record(batch_journal *j, const batch_job *job, const batch_result *r)
{
    char rec[128];
    int n;
    if (r->outcome == BATCH_DONE)
        n = snprintf(rec, sizeof rec, "ok %u %016" PRIx64 " %.3f\n", job->line, job->hash, r->seconds);
    else
        n = snprintf(rec, sizeof rec, "failed %u %016" PRIx64 " %d %d\n", job->line, job->hash, (int)r->outcome,
                     (int)r->code);
    /* one write(2) of one short line on O_APPEND: the record is whole or a torn tail, never interleaved */
    if (!write_all(j->fd, rec, (size_t)n) || fsync(j->fd) != 0) {
        fprintf(stderr, "geo batch: cannot write journal %s: %s\n", j->path, strerror(errno));
        return CLI_EXIT_IO;
    }
    return CLI_EXIT_OK;
}

void batch_journal_close(batch_journal *j)
{
    if (j->fd >= 0)
        close(j->fd);
    free(j->done);
    *j = (batch_journal){.fd = -1};
}
