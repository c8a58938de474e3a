/* The JOBS file of `geo batch`: one geo command line a line, split into words
 * as a POSIX shell would for the plain cases (single quotes, double quotes
 * with \" \\ \$ \` escapes, backslash outside quotes, # comments) and with no
 * expansion at all. What a shell would do more (pipes, redirections,
 * variables, globs, command lists) is refused rather than taken literally, so
 * a line copied from a script fails where it would have meant something else. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "batch.h"
#include "cli.h"

uint64_t batch_hash(const char *text)
{
    uint64_t h = 1469598103934665603ull; /* FNV-1a 64 */
    for (const unsigned char *p = (const unsigned char *)text; *p; p++) {
        h ^= *p;
        h *= 1099511628211ull;
    }
    return h;
}

void batch_argv_free(char **argv)
{
    if (!argv)
        return;
    for (char **a = argv; *a; a++)
        free(*a);
    free(argv);
}

typedef struct word_buf {
    char *data;
    size_t len, cap;
} word_buf;

static bool word_put(word_buf *w, char c)
{
    if (w->len + 1 >= w->cap) {
        size_t cap = w->cap ? 2 * w->cap : 64;
        char *data = realloc(w->data, cap);
        if (!data)
            return false;
        w->data = data;
        w->cap = cap;
    }
    w->data[w->len++] = c;
    w->data[w->len] = '\0';
    return true;
}

static bool argv_push(char ***argv, int *argc, char *word)
{
    char **grown = realloc(*argv, (size_t)(*argc + 2) * sizeof **argv);
    if (!grown)
        return false;
    *argv = grown;
    grown[(*argc)++] = word;
    grown[*argc] = NULL;
    return true;
}

bool batch_split(const char *text, char ***out_argv, int *out_argc, char *err, size_t err_size)
{
    char **argv = NULL;
    int argc = 0;
    word_buf w = {0};
    bool in_word = false;
    const char *p = text;
    const char *problem = NULL;
    char what[200];
    if (!argv_push(&argv, &argc, NULL)) /* argv[0] is "geo", set at the end */
        goto oom;
    argc = 0;
    for (;; p++) {
        char c = *p;
        if (c == '\0' || c == ' ' || c == '\t' || c == '\r') {
            if (in_word) {
                if (!w.data && !word_put(&w, '\0'))
                    goto oom;
                if (!argv_push(&argv, &argc, w.data))
                    goto oom;
                w = (word_buf){0};
                in_word = false;
            }
            if (c == '\0')
                break;
            continue;
        }
        if (c == '#' && !in_word)
            break; /* a comment runs to the end of the line */
        in_word = true;
        if (c == '\'') {
            for (p++; *p && *p != '\''; p++)
                if (!word_put(&w, *p))
                    goto oom;
            if (!*p) {
                problem = "unterminated single quote";
                goto bad;
            }
            if (!w.data && !word_put(&w, '\0'))
                goto oom;
        } else if (c == '"') {
            for (p++; *p && *p != '"'; p++) {
                if (*p == '\\' && p[1] && strchr("\"\\$`", p[1]))
                    p++;
                else if (*p == '$' || *p == '`') {
                    problem = "'$' or '`' inside double quotes (no expansion here: use single quotes)";
                    goto bad;
                }
                if (!word_put(&w, *p))
                    goto oom;
            }
            if (!*p) {
                problem = "unterminated double quote";
                goto bad;
            }
            if (!w.data && !word_put(&w, '\0'))
                goto oom;
        } else if (c == '\\') {
            if (!p[1]) {
                problem = "a backslash at the end of the line (lines do not continue)";
                goto bad;
            }
            if (!word_put(&w, *++p))
                goto oom;
        } else if (strchr("|&;<>()$`*?[]{}~", c)) {
            snprintf(what, sizeof what,
                     "unquoted '%c': a job is one geo command line, not shell (no pipes, redirections, "
                     "variables or globs); quote it to mean the character",
                     c);
            problem = what;
            goto bad;
        } else if (!word_put(&w, c)) {
            goto oom;
        }
    }
    /* a leading "geo" is optional: "simplify a.obj ..." and "geo simplify a.obj ..." are the same job */
    if (argc > 0 && strcmp(argv[0], "geo") == 0) {
        free(argv[0]);
        memmove(argv, argv + 1, (size_t)argc * sizeof *argv);
        argc--;
    }
    if (argc == 0) {
        batch_argv_free(argv);
        *out_argv = NULL;
        *out_argc = 0;
        return true;
    }
    {
        char *geo = strdup("geo");
        char **grown = geo ? realloc(argv, (size_t)(argc + 2) * sizeof *argv) : NULL;
        if (!grown) {
            free(geo);
            goto oom;
        }
        argv = grown;
        memmove(argv + 1, argv, (size_t)(argc + 1) * sizeof *argv);
        argv[0] = geo;
        argc++;
    }
    *out_argv = argv;
    *out_argc = argc;
    return true;
oom:
    problem = "out of memory";
bad:
    free(w.data);
    batch_argv_free(argv);
    snprintf(err, err_size, "%s", problem);
    return false;
}

/* The files a job names with -o / --output (not "-"), for the collision
 * check; `out` gets at most `max`. */
static size_t job_outputs(const batch_job *job, const char **out, size_t max)
{
    size_t n = 0;
    for (int i = 2; i < job->argc && n < max; i++) {
        const char *a = job->argv[i], *v = NULL;
        if (strcmp(a, "--") == 0)
            break;
        if ((strcmp(a, "-o") == 0 || strcmp(a, "--output") == 0) && i + 1 < job->argc)
            v = job->argv[++i];
        else if (strncmp(a, "--output=", 9) == 0)
            v = a + 9;
        else if (strncmp(a, "-o", 2) == 0 && a[2])
            v = a + 2;
        if (v && strcmp(v, "-") != 0)
            out[n++] = v;
    }
    return n;
}

/* An absolute, lexically normalised path ("a//./b" -> "/cwd/a/b"), so that
 * two spellings of one output are seen as one. Symbolic links are not followed. */
static char *normal_path(const char *path)
{
    char cwd[4096];
    size_t len = strlen(path);
    char *joined;
    if (path[0] == '/') {
        joined = strdup(path);
    } else {
        if (!getcwd(cwd, sizeof cwd))
            return strdup(path);
        joined = malloc(strlen(cwd) + len + 2);
        if (joined)
            sprintf(joined, "%s/%s", cwd, path);
    }
    if (!joined)
        return NULL;
    char *out = malloc(strlen(joined) + 2);
    if (!out) {
        free(joined);
        return NULL;
    }
    size_t o = 0;
    for (char *seg = strtok(joined, "/"); seg; seg = strtok(NULL, "/")) {
        if (strcmp(seg, ".") == 0)
            continue;
        if (strcmp(seg, "..") == 0) {
            while (o > 0 && out[--o] != '/')
                ;
            continue;
        }
        out[o++] = '/';
        size_t sl = strlen(seg);
        memcpy(out + o, seg, sl);
        o += sl;
    }
    if (o == 0)
        out[o++] = '/';
    out[o] = '\0';
    free(joined);
    return out;
}

typedef struct output_ref {
    char *path;
    uint32_t line;
} output_ref;

static int output_cmp(const void *a, const void *b)
{
    const output_ref *x = a, *y = b;
    int c = strcmp(x->path, y->path);
    return c ? c : (x->line > y->line) - (x->line < y->line);
}

/* Two jobs writing one file would race (and a rerun could not tell whose
 * output it is): refused before anything runs. */
static int check_collisions(const char *path, const batch_jobs *jobs)
{
    size_t cap = 0, n = 0;
    output_ref *refs = NULL;
    int rc = CLI_EXIT_OK;
    for (size_t i = 0; i < jobs->count; i++) {
        const char *outs[16];
        size_t k = job_outputs(&jobs->jobs[i], outs, 16);
        for (size_t j = 0; j < k; j++) {
            if (n == cap) {
                cap = cap ? 2 * cap : 64;
                output_ref *grown = realloc(refs, cap * sizeof *refs);
                if (!grown) {
                    rc = CLI_EXIT_DATA;
                    fprintf(stderr, "geo batch: out of memory\n");
                    goto done;
                }
                refs = grown;
            }
            refs[n].path = normal_path(outs[j]);
            if (!refs[n].path) {
                rc = CLI_EXIT_DATA;
                fprintf(stderr, "geo batch: out of memory\n");
                goto done;
            }
            refs[n++].line = jobs->jobs[i].line;
        }
    }
    if (n > 1)
        qsort(refs, n, sizeof *refs, output_cmp);
    for (size_t i = 1; i < n; i++)
        if (strcmp(refs[i].path, refs[i - 1].path) == 0 && refs[i].line != refs[i - 1].line) {
            fprintf(stderr, "geo batch: %s:%u: output %s is also written by line %u\n", path, refs[i].line,
                    refs[i].path, refs[i - 1].line);
            rc = CLI_EXIT_DATA;
        }
done:
    for (size_t i = 0; i < n; i++)
        free(refs[i].path);
    free(refs);
    return rc;
}

static bool known_command(const char *name)
{
    size_t count;
    const geo_cli_command *const *commands = cli_commands(&count);
    for (size_t i = 0; i < count; i++)
        if (strcmp(commands[i]->name, name) == 0)
            return true;
    return false;
}

void batch_jobs_free(batch_jobs *jobs)
{
    for (size_t i = 0; i < jobs->count; i++) {
        free(jobs->jobs[i].text);
        batch_argv_free(jobs->jobs[i].argv);
    }
    free(jobs->jobs);
    jobs->jobs = NULL;
    jobs->count = 0;
}

int batch_jobs_read(const char *path, batch_jobs *out)
{
    *out = (batch_jobs){0};
    FILE *f = fopen(path, "r");
    if (!f) {
        fprintf(stderr, "geo batch: cannot read %s: %s\n", path, strerror(errno));
        return CLI_EXIT_IO;
    }
    char *line = NULL;
    size_t line_cap = 0, cap = 0;
    ssize_t len;
    uint32_t number = 0;
    int rc = CLI_EXIT_OK;
    unsigned bad = 0;
    while ((len = getline(&line, &line_cap, f)) >= 0) {
        number++;
        if (len > 0 && line[len - 1] == '\n')
            line[--len] = '\0';
        if ((size_t)len != strlen(line)) {
            fprintf(stderr, "geo batch: %s:%u: a NUL byte in the line\n", path, number);
            rc = CLI_EXIT_DATA;
            continue;
        }
        char err[256];
        char **argv;
        int argc;
        if (!batch_split(line, &argv, &argc, err, sizeof err)) {
            if (bad++ < 20)
                fprintf(stderr, "geo batch: %s:%u: %s\n", path, number, err);
            rc = CLI_EXIT_DATA;
            continue;
        }
        if (argc == 0)
            continue;
        const char *problem = NULL;
        if (strcmp(argv[1], "batch") == 0)
            problem = "a job cannot be another geo batch";
        else if (argv[1][0] == '-' || !known_command(argv[1]))
            problem = "not a geo subcommand";
        if (problem) {
            if (bad++ < 20)
                fprintf(stderr, "geo batch: %s:%u: '%s': %s\n", path, number, argv[1], problem);
            batch_argv_free(argv);
            rc = CLI_EXIT_DATA;
            continue;
        }
        if (out->count == cap) {
            cap = cap ? 2 * cap : 64;
            batch_job *grown = realloc(out->jobs, cap * sizeof *grown);
            if (!grown) {
                batch_argv_free(argv);
                rc = CLI_EXIT_DATA;
                fprintf(stderr, "geo batch: out of memory\n");
                break;
            }
            out->jobs = grown;
        }
        batch_job *job = &out->jobs[out->count];
        job->text = strdup(line);
        if (!job->text) {
            batch_argv_free(argv);
            rc = CLI_EXIT_DATA;
            break;
        }
        job->line = number;
        job->hash = batch_hash(line);
        job->argv = argv;
        job->argc = argc;
        out->count++;
    }
    bool read_error = ferror(f);
    free(line);
    fclose(f);
    if (read_error) {
        fprintf(stderr, "geo batch: error reading %s\n", path);
        rc = CLI_EXIT_IO;
    }
    if (bad > 20)
        fprintf(stderr, "geo batch: %s: %u malformed lines in all\n", path, bad);
    if (rc == CLI_EXIT_OK)
        rc = check_collisions(path, out);
    if (rc != CLI_EXIT_OK)
        batch_jobs_free(out);
    return rc;
}
