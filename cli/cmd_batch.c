/* geo batch JOBS: runs a file of geo command lines, each as its own process,
 * on -j workers or across MPI ranks, with a journal a rerun resumes from. */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "batch.h"
#include "cli.h"
#include "geo/core.h"

/* The progress line is redrawn at most this often. */
#define BATCH_PROGRESS_SECONDS 0.2

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo batch JOBS [-j N] [--journal FILE] [--timeout S] [--memory MB] [--keep-going]\n"
            "       mpirun -np N geo batch JOBS [options]\n\n"
            "Runs every job of the file JOBS, each as its own geo process, so a job that\n"
            "crashes, aborts or runs out of memory takes only itself down.\n\n"
            "JOBS holds one geo command line a line, with or without the leading 'geo':\n"
            "  simplify models/bunny.obj --ratio 0.1 -o 'out/bunny 10.obj'   # a comment\n"
            "Words split as in a POSIX shell ('single', \"double\" quotes, backslash), #\n"
            "starts a comment, blank lines are skipped; nothing is expanded, and unquoted\n"
            "| & ; < > ( ) $ ` * ? [ ] { } ~ are refused. Relative paths are relative to\n"
            "the current directory. Every line is checked before any job runs: a malformed\n"
            "line, an unknown subcommand, or an output (-o) two jobs would both write is\n"
            "reported as JOBS:LINE and nothing runs. A job's stdin is /dev/null, its stdout\n"
            "is the batch's; its stderr is kept, and its last line is shown if it fails.\n\n"
            "  -j, --jobs N       run N jobs at once (default: one per core)\n"
            "  --journal FILE     record each finished job (fsync'd); a rerun with the same\n"
            "                     journal skips the jobs that succeeded (line number and the\n"
            "                     line's text must match: an edited line runs again) and redoes\n"
            "                     the failed and unfinished ones\n"
            "  --timeout S        kill a job (its whole process group) after S seconds:\n"
            "                     SIGTERM, then SIGKILL 2 s later\n"
            "  --memory MB        cap each job's address space at MB MiB (RLIMIT_AS): past it\n"
            "                     allocations fail in that job alone\n"
            "  --keep-going       run every job whatever fails (default: start no new job\n"
            "                     after the first failure, let the running ones finish)\n"
            CLI_HELP_QUIET
            "At the end every failed job is listed (JOBS:LINE, exit code or signal, the last\n"
            "line of its stderr). Exit status: 0 when every job succeeded, 1 when a job\n"
            "failed or was not run, 2 bad options, 3 JOBS or the journal unreadable or\n"
            "unwritable, 4 launched on several MPI ranks by a geo built without MPI.\n"
            "Under MPI (mpirun, srun) rank 0 reads JOBS, keeps the journal and the summary\n"
            "and hands out one job at a time to each other rank as it becomes free; -j is\n"
            "then not used. A progress line is drawn when stderr is a terminal.\n");
}

/* ---- the run ---- */
struct batch_run {
    const char *jobs_path;
    batch_jobs jobs;
    batch_journal journal;
    bool has_journal, keep_going, quiet, progress;
    bool *skip;
    size_t next, skipped, ok, failed, to_run;
    bool stop;
    int rc; /* the worst error of the run itself (journal), else 0 */
    batch_result *failures;
    size_t failure_count, failure_cap;
    double started, drawn;
    bool line_shown;
};

typedef struct batch_options {
    const char *jobs_path, *journal_path;
    uint32_t workers;
    batch_limits limits;
    bool keep_going, quiet;
} batch_options;

const batch_job *batch_run_job(const batch_run *run, int32_t index)
{
    return &run->jobs.jobs[index];
}

int32_t batch_run_next(batch_run *run)
{
    if (run->stop)
        return -1;
    while (run->next < run->jobs.count && run->skip[run->next])
        run->next++;
    return run->next < run->jobs.count ? (int32_t)run->next++ : -1;
}

static void progress_clear(batch_run *run)
{
    if (run->line_shown)
        fputs("\r\033[K", stderr);
    run->line_shown = false;
}

void batch_run_progress(batch_run *run, size_t running)
{
    if (!run->progress)
        return;
    double now = geo_wall_seconds();
    if (now - run->drawn < BATCH_PROGRESS_SECONDS)
        return;
    run->drawn = now;
    size_t finished = run->ok + run->failed;
    double elapsed = now - run->started;
    double rate = elapsed > 0 ? (double)finished / elapsed : 0;
    char eta[32] = "--";
    if (rate > 0 && finished > 0) {
        double left = (double)(run->to_run - finished) / rate;
        if (left < 360000)
            snprintf(eta, sizeof eta, "%d:%02d", (int)left / 60, (int)left % 60);
    }
    fprintf(stderr, "\r\033[Kgeo batch: %zu done, %zu failed, %zu running, %zu total, %.1f jobs/s, ETA %s",
            run->ok, run->failed, running, run->to_run, rate, eta);
    fflush(stderr);
    run->line_shown = true;
}

int batch_run_finish(batch_run *run, const batch_result *r)
{
    const batch_job *job = &run->jobs.jobs[r->index];
    if (run->has_journal && !run->rc) {
        int rc = batch_journal_record(&run->journal, job, r);
        if (rc) {
            run->rc = rc;
            run->stop = true; /* what is not journaled would run again: go no further */
        }
    }
    if (r->outcome == BATCH_DONE) {
        run->ok++;
        return run->rc;
    }
    run->failed++;
    if (!run->keep_going)
        run->stop = true;
    if (run->failure_count == run->failure_cap) {
        size_t cap = run->failure_cap ? 2 * run->failure_cap : 16;
        batch_result *grown = realloc(run->failures, cap * sizeof *grown);
        if (!grown)
            return run->rc;
        run->failures = grown;
        run->failure_cap = cap;
    }
    run->failures[run->failure_count++] = *r;
    return run->rc;
}

void batch_run_note_workers(const batch_run *run, size_t workers)
{
    if (!run->quiet && workers > run->to_run)
        fprintf(stderr, "geo batch: %zu worker rank(s) for %zu job(s) to run: %zu stay idle\n", workers,
                run->to_run, workers - run->to_run);
}

static void describe(const batch_run *run, const batch_result *r)
{
    const batch_job *job = &run->jobs.jobs[r->index];
    char what[128];
    switch ((batch_outcome)r->outcome) {
    case BATCH_EXITED: snprintf(what, sizeof what, "exit %d", r->code); break;
    case BATCH_SIGNALLED: snprintf(what, sizeof what, "killed by signal %d (%s)", r->code, strsignal(r->code)); break;
    case BATCH_TIMED_OUT: snprintf(what, sizeof what, "timed out after %.1f s, killed", r->seconds); break;
    case BATCH_NOT_STARTED: snprintf(what, sizeof what, "not started"); break;
    case BATCH_DONE: snprintf(what, sizeof what, "ok"); break;
    }
    fprintf(stderr, "geo batch: %s:%u: %s%s%s\n", run->jobs_path, job->line, what, r->message[0] ? ": " : "",
            r->message);
}

static int result_line_cmp(const void *a, const void *b)
{
    const batch_result *x = a, *y = b;
    return (x->index > y->index) - (x->index < y->index);
}

int batch_run_end(batch_run *run)
{
    progress_clear(run);
    size_t not_run = run->to_run - run->ok - run->failed;
    if (run->failure_count > 1)
        qsort(run->failures, run->failure_count, sizeof *run->failures, result_line_cmp);
    for (size_t i = 0; i < run->failure_count; i++)
        describe(run, &run->failures[i]);
    if (!run->quiet || run->failed || not_run) {
        fprintf(stderr, "geo batch: %zu job(s): %zu ok, %zu failed", run->jobs.count, run->ok, run->failed);
        if (not_run)
            fprintf(stderr, ", %zu not run", not_run);
        if (run->skipped)
            fprintf(stderr, ", %zu skipped (done before, in the journal)", run->skipped);
        fprintf(stderr, " in %.2f s\n", geo_wall_seconds() - run->started);
    }
    int rc = run->rc ? run->rc : (run->failed || not_run) ? CLI_EXIT_DATA : CLI_EXIT_OK;
    if (run->has_journal)
        batch_journal_close(&run->journal);
    batch_jobs_free(&run->jobs);
    free(run->skip);
    free(run->failures);
    free(run);
    return rc;
}

/* Reads JOBS and the journal; NULL with *rc set when either is refused. */
static batch_run *run_create(const batch_options *o, int *rc)
{
    batch_run *run = calloc(1, sizeof *run);
    if (!run) {
        fprintf(stderr, "geo batch: out of memory\n");
        *rc = CLI_EXIT_DATA;
        return NULL;
    }
    run->jobs_path = o->jobs_path;
    run->keep_going = o->keep_going;
    run->quiet = o->quiet;
    run->progress = isatty(2) && !o->quiet;
    *rc = batch_jobs_read(o->jobs_path, &run->jobs);
    if (*rc) {
        free(run);
        return NULL;
    }
    run->skip = calloc(run->jobs.count + 1, sizeof *run->skip);
    if (!run->skip) {
        fprintf(stderr, "geo batch: out of memory\n");
        *rc = CLI_EXIT_DATA;
        batch_jobs_free(&run->jobs);
        free(run);
        return NULL;
    }
    if (o->journal_path) {
        *rc = batch_journal_open(&run->journal, o->journal_path, o->jobs_path);
        if (*rc) {
            batch_journal_close(&run->journal);
            batch_jobs_free(&run->jobs);
            free(run->skip);
            free(run);
            return NULL;
        }
        run->has_journal = true;
        for (size_t i = 0; i < run->jobs.count; i++)
            if (batch_journal_has(&run->journal, &run->jobs.jobs[i])) {
                run->skip[i] = true;
                run->skipped++;
            }
    }
    run->to_run = run->jobs.count - run->skipped;
    run->started = geo_wall_seconds();
    run->drawn = run->started - BATCH_PROGRESS_SECONDS;
    return run;
}

#ifdef GEO_HAVE_MPI
static batch_run *master_create(void *user, int *rc)
{
    return run_create(user, rc);
}
#endif

/* ---- on one machine ---- */
static int run_local(const batch_options *o)
{
    int rc;
    batch_run *run = run_create(o, &rc);
    if (!run)
        return rc;
    size_t workers = o->workers;
    if (workers > run->to_run)
        workers = run->to_run ? run->to_run : 1;
    batch_pool pool;
    if (!batch_pool_init(&pool, workers, &o->limits)) {
        fprintf(stderr, "geo batch: out of memory\n");
        run->rc = CLI_EXIT_DATA;
        return batch_run_end(run);
    }
    for (;;) {
        int32_t index;
        while (pool.running < pool.size && (index = batch_run_next(run)) >= 0) {
            batch_result failed;
            if (!batch_pool_start(&pool, index, run->jobs.jobs[index].argv, &failed))
                batch_run_finish(run, &failed);
        }
        if (pool.running == 0)
            break;
        batch_result done;
        if (batch_pool_wait(&pool, BATCH_PROGRESS_SECONDS, &done))
            batch_run_finish(run, &done);
        batch_run_progress(run, pool.running);
    }
    batch_pool_free(&pool);
    return batch_run_end(run);
}

#ifndef GEO_HAVE_MPI
/* Under an MPI launcher: the MPI build of geo installed beside this one
 * (geo-mpi), which the plain geo is not linked with so that no other
 * command pays for loading MPI's libraries. Returns only when there is
 * none to run. */
static void exec_mpi_build(int argc, char **argv)
{
#ifdef GEO_MPI_EXECUTABLE
    char path[4096];
    if (!cli_executable_dir(path, sizeof path) || strlen(path) + sizeof "/" GEO_MPI_EXECUTABLE > sizeof path)
        return;
    strcat(path, "/" GEO_MPI_EXECUTABLE);
    char **args = calloc((size_t)argc + 2, sizeof *args);
    if (!args)
        return;
    args[0] = path;
    args[1] = "batch";
    for (int i = 1; i < argc; i++)
        args[i + 1] = argv[i];
    execv(path, args);
    free(args);
#else
    (void)argc, (void)argv;
#endif
}
#endif

/* ---- MPI launch detection ---- */
/* The launchers' own variables: Open MPI's mpirun, PMIx (Open MPI 5, Slurm
 * with pmix) and PMI-1/2 (MPICH's hydra, Slurm's srun --mpi=pmi2). Looking
 * rather than always calling MPI_Init keeps a plain `geo batch` free of MPI's
 * start-up (a singleton init probes the network and can take a second or
 * fail in a container), and the jobs it forks never init at all. */
static long launcher_value(const char *const *names)
{
    for (const char *const *n = names; *n; n++) {
        const char *v = getenv(*n);
        if (v && *v)
            return strtol(v, NULL, 10);
    }
    return -1;
}

static const char *const size_vars[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE", "MPI_LOCALNRANKS", NULL};
static const char *const rank_vars[] = {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK", NULL};

bool batch_mpi_launched(void)
{
    return launcher_value(size_vars) >= 0 || launcher_value(rank_vars) >= 0;
}

static int run(int argc, char **argv)
{
    enum { O_JOURNAL = 256, O_TIMEOUT, O_MEMORY, O_KEEP_GOING };
    static const struct option longopts[] = {{"jobs", required_argument, 0, 'j'},
                                             {"journal", required_argument, 0, O_JOURNAL},
                                             {"timeout", required_argument, 0, O_TIMEOUT},
                                             {"memory", required_argument, 0, O_MEMORY},
                                             {"keep-going", no_argument, 0, O_KEEP_GOING},
                                             CLI_LONGOPT_QUIET,
                                             {"help", no_argument, 0, 'h'},
                                             {0, 0, 0, 0}};
    batch_options o = {0};
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    o.workers = cores > 0 ? (uint32_t)(cores < 256 ? cores : 256) : 1;
    int c;
    while ((c = getopt_long(argc, argv, "j:qh", longopts, NULL)) != -1) {
        switch (c) {
        case 'j':
            if (!cli_parse_uint("batch", "-j", optarg, 1, 256, &o.workers))
                return CLI_EXIT_USAGE;
            break;
        case O_JOURNAL: o.journal_path = optarg; break;
        case O_TIMEOUT: {
            float s;
            if (!cli_parse_float("batch", "--timeout", optarg, &s))
                return CLI_EXIT_USAGE;
            if (!(s > 0) || s > 1e7f)
                return cli_usage_error("batch", "--timeout: expected seconds above 0, got '%s'", optarg);
            o.limits.timeout = s;
            break;
        }
        case O_MEMORY: {
            uint32_t mb;
            if (!cli_parse_uint("batch", "--memory", optarg, 16, 1u << 24, &mb))
                return CLI_EXIT_USAGE;
            o.limits.memory_bytes = (uint64_t)mb << 20;
            break;
        }
        case O_KEEP_GOING: o.keep_going = true; break;
        case 'q': o.quiet = true; break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("batch", "unknown option");
        }
    }
    if (optind + 1 != argc)
        return cli_usage_error("batch", "expected one JOBS file");
    o.jobs_path = argv[optind];
    /* the jobs' processes are reaped by waitpid: none must be auto-reaped */
    signal(SIGCHLD, SIG_DFL);

    if (batch_mpi_launched()) {
#ifdef GEO_HAVE_MPI
        bool local = false;
        int rc = batch_mpi_main(&o.limits, master_create, &o, &local);
        if (!local)
            return rc;
#else
        if (launcher_value(size_vars) > 1) {
            exec_mpi_build(argc, argv);
            if (launcher_value(rank_vars) <= 0)
                fprintf(stderr, "geo batch: launched on %ld MPI ranks, but this geo is built without MPI "
                                "(GEO_WITH_MPI, Debian libopenmpi-dev)\n",
                        launcher_value(size_vars));
            return CLI_EXIT_UNSUPPORTED;
        }
#endif
    }
    return run_local(&o);
}

const geo_cli_command geo_cli_cmd_batch = {"batch", "run a file of geo jobs in parallel or under MPI, resumable",
                                           run, NULL};
