/* bench_batch: `geo batch` against GNU parallel (Debian `parallel`) running
 * the very same command lines, one geo process per job either way: N
 * simplify jobs on a real mesh (the Stanford bunny of ../shared/data, else
 * the tea pot of data/ tessellated), with 1 and 2 local workers and, when
 * mpirun is there, 3 MPI ranks (rank 0 dispatches, 2 run jobs). Wall time
 * and the CPU time of the whole process tree (wait4 of the launcher, which
 * has waited for every job) are medians of GEO_BENCH_RUNS runs (default 3);
 * GEO_BENCH_BATCH_JOBS sets N (default 40). */
#define _DEFAULT_SOURCE /* wait4 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "benchutil.h"

#ifndef GEO_CLI_PATH
#define GEO_CLI_PATH "geo"
#endif

typedef struct sample {
    double wall, cpu;
    int ok;
} sample;

/* Runs argv with stdin from `in` (may be NULL), stdout and stderr to `log`. */
static sample run(char *const argv[], const char *in, const char *log)
{
    sample s = {0};
    fflush(stdout);
    double w0 = geo_wall_seconds();
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) {
            dup2(fd, 1);
            dup2(fd, 2);
            close(fd);
        }
        int ifd = open(in ? in : "/dev/null", O_RDONLY);
        if (ifd >= 0) {
            dup2(ifd, 0);
            close(ifd);
        }
        execvp(argv[0], argv);
        fprintf(stderr, "cannot run %s: %s\n", argv[0], strerror(errno));
        _exit(127);
    }
    if (pid < 0)
        return s;
    int status = 0;
    struct rusage ru;
    wait4(pid, &status, 0, &ru);
    s.wall = geo_wall_seconds() - w0;
    s.cpu = ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6 + ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6;
    s.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    return s;
}

static int have(const char *program)
{
    char cmd[256];
    snprintf(cmd, sizeof cmd, "command -v %s > /dev/null 2>&1", program);
    return system(cmd) == 0;
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && st.st_size > 0;
}

typedef struct config {
    const char *name;
    char *argv[16];
    const char *stdin_file;
} config;

int main(void)
{
    const char *geo = getenv("GEO_BIN") ? getenv("GEO_BIN") : GEO_CLI_PATH;
    int n = getenv("GEO_BENCH_BATCH_JOBS") ? atoi(getenv("GEO_BENCH_BATCH_JOBS")) : 40;
    int runs = getenv("GEO_BENCH_RUNS") ? atoi(getenv("GEO_BENCH_RUNS")) : 3;
    if (n < 1)
        n = 40;
    if (runs < 1)
        runs = 3;
    const char *cache = bench_cache_dir();
    char dir[1024], input[1200], jobs[1200], par[1200], log[1200], out[1300];
    snprintf(dir, sizeof dir, "%s/batch", cache);
    mkdir(dir, 0755);
    snprintf(log, sizeof log, "%s/run.log", dir);

    /* the input: a real scan when the shared data is there */
    const char *shared = getenv("GEO_SHARED_DATA");
    char bunny[1024] = "";
    if (shared)
        snprintf(bunny, sizeof bunny, "%s/models/stanford-bunny.obj", shared);
    const char *what;
    if (bunny[0] && exists(bunny)) {
        snprintf(input, sizeof input, "%s", bunny);
        what = "Stanford bunny (35,947 vertices)";
    } else {
        snprintf(input, sizeof input, "%s/teapot.obj", dir);
        what = "data/teapot.bpt tessellated at level 32";
        if (!exists(input)) {
            char *argv[] = {(char *)geo, "tessellate", GEO_BENCH_DATA_DIR "/teapot.bpt", "--level", "32",
                            "-o", input, "-q", NULL};
            if (!run(argv, NULL, log).ok) {
                fprintf(stderr, "bench_batch: cannot make %s (see %s)\n", input, log);
                return 1;
            }
        }
    }
    /* the same command lines for both: geo batch takes them without the
     * program, parallel runs them as they are */
    snprintf(jobs, sizeof jobs, "%s/jobs.txt", dir);
    snprintf(par, sizeof par, "%s/parallel.txt", dir);
    FILE *fj = fopen(jobs, "w"), *fp = fopen(par, "w");
    if (!fj || !fp) {
        fprintf(stderr, "bench_batch: cannot write %s\n", dir);
        return 1;
    }
    for (int i = 0; i < n; i++) {
        snprintf(out, sizeof out, "%s/out_%d.obj", dir, i);
        fprintf(fj, "simplify '%s' --ratio 0.%02d -o '%s' -q\n", input, 5 + i % 40, out);
        fprintf(fp, "'%s' simplify '%s' --ratio 0.%02d -o '%s' -q\n", geo, input, 5 + i % 40, out);
    }
    fclose(fj);
    fclose(fp);

    config configs[6];
    size_t nc = 0;
    configs[nc++] = (config){"geo batch -j 1", {(char *)geo, "batch", jobs, "-j", "1", "-q", NULL}, NULL};
    configs[nc++] = (config){"geo batch -j 2", {(char *)geo, "batch", jobs, "-j", "2", "-q", NULL}, NULL};
    int par_ok = have("parallel");
    if (par_ok) {
        configs[nc++] = (config){"parallel -j 1", {"parallel", "-j", "1", NULL}, par};
        configs[nc++] = (config){"parallel -j 2", {"parallel", "-j", "2", NULL}, par};
    }
    int mpi_ok = have("mpirun");
    if (mpi_ok) {
        setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
        setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
        configs[nc++] = (config){"mpirun -np 3 geo batch",
                                 {"mpirun", "--oversubscribe", "-np", "3", (char *)geo, "batch", jobs, "-q", NULL},
                                 NULL};
    }

    printf("%d simplify jobs on the %s, %d run(s) each, medians; CPU = the whole process tree\n", n, what, runs);
    printf("%-24s %9s %9s %9s %9s\n", "runner", "wall s", "CPU s", "jobs/s", "speedup");
    double base = 0;
    for (size_t c = 0; c < nc; c++) {
        double wall[16], cpu[16];
        int r, ok = 1;
        for (r = 0; r < runs && r < 16; r++) {
            sample s = run(configs[c].argv, configs[c].stdin_file, log);
            wall[r] = s.wall;
            cpu[r] = s.cpu;
            ok &= s.ok;
        }
        for (int i = 0; i < n && ok; i++) {
            snprintf(out, sizeof out, "%s/out_%d.obj", dir, i);
            ok = exists(out);
        }
        if (!ok) {
            printf("%-24s failed (see %s)\n", configs[c].name, log);
            continue;
        }
        double w = bench_median(wall, (size_t)r), u = bench_median(cpu, (size_t)r);
        if (c == 0)
            base = w;
        printf("%-24s %9.2f %9.2f %9.1f %8.2fx\n", configs[c].name, w, u, n / w, base / w);
    }
    if (!par_ok)
        printf("parallel: not found (Debian parallel): not measured\n");
    if (!mpi_ok)
        printf("mpirun: not found (Debian openmpi-bin): not measured\n");
    printf("speedup: wall of geo batch -j 1 over each; %ld core(s) online\n", sysconf(_SC_NPROCESSORS_ONLN));
    return 0;
}
