/* `mpirun -np N geo batch JOBS`: rank 0 reads JOBS, keeps the journal and
 * the summary, and hands out one job at a time to each of the other ranks
 * when it says it is free (so a slow job holds up nobody's queue: there are
 * no queues). A worker runs the job as a child process, exactly as the local
 * driver does (batch_pool.c), and sends back its batch_result.
 *
 *   worker -> 0   TAG_RESULT  batch_result (index -1: "ready", the first one)
 *   0 -> worker   TAG_JOB     int32 index, then the line's text with its NUL
 *   0 -> worker   TAG_STOP    nothing left: the worker leaves
 *
 * Workers get the text, not just an index, so they need not see JOBS: only
 * the files the jobs name must be shared. */
#define _POSIX_C_SOURCE 200809L
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "batch.h"
#include "cli.h"
#include "geo/core.h"

enum { TAG_RESULT = 1, TAG_JOB = 2, TAG_STOP = 3 };

/* Rank 0 checks for messages this often while it has nothing to do: Open
 * MPI's blocking receive spins a core, which here belongs to the jobs. */
#define BATCH_MPI_IDLE_NS 1000000L

static int send_job(const batch_run *run, int32_t index, int rank)
{
    const batch_job *job = batch_run_job(run, index);
    size_t len = strlen(job->text) + 1;
    char *msg = malloc(sizeof index + len);
    if (!msg)
        return MPI_ERR_NO_MEM;
    memcpy(msg, &index, sizeof index);
    memcpy(msg + sizeof index, job->text, len);
    int rc = MPI_Send(msg, (int)(sizeof index + len), MPI_BYTE, rank, TAG_JOB, MPI_COMM_WORLD);
    free(msg);
    return rc;
}

static int master(int size, batch_run *(*create)(void *, int *), void *user)
{
    int rc = CLI_EXIT_OK;
    batch_run *run = create(user, &rc);
    if (run)
        batch_run_note_workers(run, (size_t)size - 1);
    int active = size - 1; /* workers not yet told to stop */
    size_t busy = 0;
    while (active > 0) {
        int flag = 0;
        MPI_Status st;
        MPI_Iprobe(MPI_ANY_SOURCE, TAG_RESULT, MPI_COMM_WORLD, &flag, &st);
        if (!flag) {
            if (run)
                batch_run_progress(run, busy);
            struct timespec ts = {0, BATCH_MPI_IDLE_NS};
            nanosleep(&ts, NULL);
            continue;
        }
        batch_result r;
        MPI_Recv(&r, (int)sizeof r, MPI_BYTE, st.MPI_SOURCE, TAG_RESULT, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (r.index >= 0 && run) {
            busy--;
            batch_run_finish(run, &r);
        }
        int32_t next = run ? batch_run_next(run) : -1;
        if (next >= 0 && send_job(run, next, st.MPI_SOURCE) == MPI_SUCCESS) {
            busy++;
        } else {
            MPI_Send(NULL, 0, MPI_BYTE, st.MPI_SOURCE, TAG_STOP, MPI_COMM_WORLD);
            active--;
        }
        if (run)
            batch_run_progress(run, busy);
    }
    return run ? batch_run_end(run) : rc;
}

static int worker(const batch_limits *limits)
{
    batch_pool pool;
    if (!batch_pool_init(&pool, 1, limits))
        return CLI_EXIT_DATA;
    batch_result r;
    memset(&r, 0, sizeof r);
    r.index = -1;
    MPI_Send(&r, (int)sizeof r, MPI_BYTE, 0, TAG_RESULT, MPI_COMM_WORLD);
    for (;;) {
        MPI_Status st;
        MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
        int count = 0;
        MPI_Get_count(&st, MPI_BYTE, &count);
        char *msg = malloc(count > 0 ? (size_t)count : 1);
        if (!msg)
            break;
        MPI_Recv(msg, count, MPI_BYTE, 0, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        if (st.MPI_TAG != TAG_JOB || count < (int)sizeof(int32_t) + 1) {
            free(msg);
            break;
        }
        int32_t index;
        memcpy(&index, msg, sizeof index);
        msg[count - 1] = '\0';
        char **argv;
        int argc;
        char err[256];
        if (!batch_split(msg + sizeof index, &argv, &argc, err, sizeof err) || argc == 0) {
            memset(&r, 0, sizeof r);
            r.index = index;
            r.outcome = BATCH_NOT_STARTED;
            snprintf(r.message, sizeof r.message, "rank cannot read the job: %s", err);
        } else {
            if (batch_pool_start(&pool, index, argv, &r))
                while (!batch_pool_wait(&pool, 3600, &r))
                    ;
            batch_argv_free(argv);
        }
        free(msg);
        MPI_Send(&r, (int)sizeof r, MPI_BYTE, 0, TAG_RESULT, MPI_COMM_WORLD);
    }
    batch_pool_free(&pool);
    return CLI_EXIT_OK;
}

int batch_mpi_main(const batch_limits *limits, batch_run *(*create)(void *user, int *rc), void *user, bool *local)
{
    *local = false;
    if (MPI_Init(NULL, NULL) != MPI_SUCCESS) {
        fprintf(stderr, "geo batch: MPI_Init failed\n");
        return CLI_EXIT_IO;
    }
    int rank = 0, size = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    int rc = CLI_EXIT_OK;
    if (size == 1)
        *local = true; /* one rank: the local driver, with its -j workers */
    else if (rank == 0)
        rc = master(size, create, user);
    else
        rc = worker(limits);
    MPI_Finalize();
    return rc;
}
