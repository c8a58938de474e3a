/* `geo batch`: the pieces shared by its files.
 *   batch_jobs.c     the JOBS file: shell-like words, one geo command a line
 *   batch_pool.c     jobs as child processes (fork/exec of this geo), limits
 *   batch_journal.c  the append-only journal a rerun resumes from
 *   batch_mpi.c      rank 0 hands jobs to the other ranks (GEO_WITH_MPI)
 *   cmd_batch.c      options, the local driver, progress and the summary */
#ifndef GEO_CLI_BATCH_H
#define GEO_CLI_BATCH_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

/* ---- the JOBS file ---- */
typedef struct batch_job {
    uint32_t line;   /* 1-based line number in JOBS */
    uint64_t hash;   /* FNV-1a of the line's text: a job's identity with its line */
    char *text;      /* the line as written (no newline) */
    char **argv;     /* "geo", the subcommand, its arguments; NULL-terminated */
    int argc;
} batch_job;

typedef struct batch_jobs {
    batch_job *jobs;
    size_t count;
} batch_jobs;

/* Reads and checks every line of `path` before any job runs: malformed lines,
 * unknown subcommands and outputs (-o) that two jobs would both write are
 * reported as "JOBS:LINE: ..." on stderr. Returns an exit code. */
int batch_jobs_read(const char *path, batch_jobs *out);
void batch_jobs_free(batch_jobs *jobs);
/* Splits one job line into words (argv[0] = "geo"); an empty line or a
 * comment gives argc 0. False with a message in `err` for a malformed line. */
bool batch_split(const char *text, char ***argv, int *argc, char *err, size_t err_size);
void batch_argv_free(char **argv);
uint64_t batch_hash(const char *text);

/* ---- one job's outcome ---- */
typedef enum batch_outcome {
    BATCH_DONE = 0,   /* exit status 0 */
    BATCH_EXITED,     /* a non-zero exit status (code) */
    BATCH_SIGNALLED,  /* killed by signal `code` */
    BATCH_TIMED_OUT,  /* past --timeout: its process group was killed */
    BATCH_NOT_STARTED /* fork or exec failed */
} batch_outcome;

/* Fixed size and plain bytes: it travels between MPI ranks as it is. */
typedef struct batch_result {
    int32_t index;   /* into batch_jobs.jobs; -1: none (an MPI worker's first "ready") */
    int32_t outcome; /* batch_outcome */
    int32_t code;    /* exit status or signal number */
    int32_t reserved;
    double seconds;  /* wall time of the job */
    char message[512]; /* the last line of its stderr */
} batch_result;

/* ---- child processes ---- */
typedef struct batch_limits {
    double timeout;        /* seconds, 0: none */
    uint64_t memory_bytes; /* RLIMIT_AS of each job, 0: none */
} batch_limits;

typedef struct batch_slot batch_slot;
typedef struct batch_pool {
    batch_slot *slots;
    size_t size, running;
    batch_limits limits;
} batch_pool;

bool batch_pool_init(batch_pool *pool, size_t size, const batch_limits *limits);
void batch_pool_free(batch_pool *pool); /* kills what still runs */
/* Starts a job in a free slot (there must be one). False when it could not
 * start, with *failed filled in. */
bool batch_pool_start(batch_pool *pool, int32_t index, char *const argv[], batch_result *failed);
/* Waits up to `max_wait` seconds for a job to end; true with *done filled in
 * when one did. Enforces the timeouts meanwhile. */
bool batch_pool_wait(batch_pool *pool, double max_wait, batch_result *done);

/* ---- the journal ---- */
typedef struct batch_key {
    uint32_t line;
    uint64_t hash;
} batch_key;

typedef struct batch_journal {
    int fd;
    const char *path;
    batch_key *done; /* the jobs that succeeded, sorted */
    size_t done_count;
} batch_journal;

/* Opens (creating) the journal for `jobs_path`: a journal written for
 * another JOBS file is refused. Returns an exit code. */
int batch_journal_open(batch_journal *journal, const char *path, const char *jobs_path);
bool batch_journal_has(const batch_journal *journal, const batch_job *job);
/* Appends one record and makes it durable (fsync). Returns an exit code. */
int batch_journal_record(batch_journal *journal, const batch_job *job, const batch_result *result);
void batch_journal_close(batch_journal *journal);

/* ---- the run, shared by the local and the MPI driver ---- */
typedef struct batch_run batch_run;
/* The next job to start (its index), or -1 when none is left to start. */
int32_t batch_run_next(batch_run *run);
/* Records a finished job: journal, counts, failures, progress. Returns an
 * exit code (3 when the journal cannot be written: the run stops). */
int batch_run_finish(batch_run *run, const batch_result *result);
/* Redraws the progress line (on a terminal only) with `running` jobs. */
void batch_run_progress(batch_run *run, size_t running);
const batch_job *batch_run_job(const batch_run *run, int32_t index);
/* Says so when there are more worker ranks than jobs to run (the rest idle). */
void batch_run_note_workers(const batch_run *run, size_t workers);
/* Prints the failures and the summary, frees the run; returns the batch's exit code. */
int batch_run_end(batch_run *run);

/* ---- MPI ---- */
/* Whether an MPI launcher started this process (its environment says so). */
bool batch_mpi_launched(void);
/* Runs the batch across the ranks. rank 0 calls `master` once it knows the
 * world (it reads JOBS and returns the run, or NULL with *rc set); the other
 * ranks run what it sends them. Returns this rank's exit code. When the world
 * has one rank, *local is set and nothing runs: the caller runs locally. */
int batch_mpi_main(const batch_limits *limits, batch_run *(*master)(void *user, int *rc), void *user,
                   bool *local);

#endif
