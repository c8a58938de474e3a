/* The jobs of `geo batch` as child processes: each one is this very geo
 * binary (/proc/self/exe) exec'd with the job's words, in a process group of
 * its own, so that a crash, an abort or a runaway allocation stays in that
 * process and a timeout can kill the job and anything it started. */
#define _GNU_SOURCE /* close_range, pipe2 */
#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "batch.h"
#include "geo/core.h"

/* After SIGTERM (which lets geo remove a named temporary file) a job that
 * is still there this long is killed outright. */
#define BATCH_KILL_GRACE_SECONDS 2.0

enum { TAIL_SIZE = 2048 };

struct batch_slot {
    pid_t pid; /* 0: free */
    int err_fd; /* the read end of the job's stderr, -1 once at EOF */
    int32_t index;
    double started, term_sent; /* term_sent 0: not yet */
    bool timed_out;
    char tail[TAIL_SIZE]; /* the last bytes of its stderr */
    size_t tail_len;
};

bool batch_pool_init(batch_pool *pool, size_t size, const batch_limits *limits)
{
    pool->slots = calloc(size, sizeof *pool->slots);
    pool->size = size;
    pool->running = 0;
    pool->limits = *limits;
    return pool->slots != NULL;
}

void batch_pool_free(batch_pool *pool)
{
    for (size_t i = 0; i < pool->size; i++) {
        batch_slot *s = &pool->slots[i];
        if (!s->pid)
            continue;
        kill(-s->pid, SIGKILL);
        waitpid(s->pid, NULL, 0);
        if (s->err_fd >= 0)
            close(s->err_fd);
    }
    free(pool->slots);
    pool->slots = NULL;
    pool->size = pool->running = 0;
}

/* In the child, between fork and exec: only async-signal-safe calls. */
static void child(int err_fd, pid_t parent, const batch_limits *limits, char *const argv[])
{
    setpgid(0, 0);
    /* a batch killed with -9 takes its jobs with it: a rerun then redoes them
     * alone, never beside an orphan still writing the same output */
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent)
        _exit(127);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, NULL);
    int null = open("/dev/null", O_RDONLY);
    if (null >= 0 && null != 0) {
        dup2(null, 0);
        close(null);
    }
    dup2(err_fd, 2);
    if (err_fd != 2)
        close(err_fd);
    if (limits->memory_bytes) {
        struct rlimit rl = {(rlim_t)limits->memory_bytes, (rlim_t)limits->memory_bytes};
        setrlimit(RLIMIT_AS, &rl);
    }
    /* nothing of the batch's (other jobs' pipes, an MPI launcher's sockets) leaks into a job */
    if (close_range(3, ~0u, 0) != 0)
        for (int fd = 3; fd < 1024; fd++)
            close(fd);
    execv("/proc/self/exe", argv);
    static const char msg[] = "geo batch: cannot exec /proc/self/exe\n";
    ssize_t ignored = write(2, msg, sizeof msg - 1);
    (void)ignored;
    _exit(127);
}

bool batch_pool_start(batch_pool *pool, int32_t index, char *const argv[], batch_result *failed)
{
    batch_slot *s = NULL;
    for (size_t i = 0; i < pool->size && !s; i++)
        if (!pool->slots[i].pid)
            s = &pool->slots[i];
    memset(failed, 0, sizeof *failed);
    failed->index = index;
    failed->outcome = BATCH_NOT_STARTED;
    if (!s) {
        snprintf(failed->message, sizeof failed->message, "no free worker");
        return false;
    }
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) {
        snprintf(failed->message, sizeof failed->message, "pipe: %s", strerror(errno));
        return false;
    }
    pid_t parent = getpid();
    pid_t pid = fork();
    if (pid < 0) {
        snprintf(failed->message, sizeof failed->message, "fork: %s", strerror(errno));
        close(fds[0]);
        close(fds[1]);
        return false;
    }
    if (pid == 0) {
        close(fds[0]);
        child(fds[1], parent, &pool->limits, argv);
    }
    setpgid(pid, pid); /* also here, so a timeout right away finds the group */
    close(fds[1]);
    fcntl(fds[0], F_SETFL, fcntl(fds[0], F_GETFL) | O_NONBLOCK);
    memset(s, 0, sizeof *s);
    s->pid = pid;
    s->err_fd = fds[0];
    s->index = index;
    s->started = geo_wall_seconds();
    pool->running++;
    return true;
}

static void tail_append(batch_slot *s, const char *data, size_t n)
{
    if (n >= TAIL_SIZE) {
        data += n - TAIL_SIZE;
        n = TAIL_SIZE;
    }
    if (s->tail_len + n > TAIL_SIZE) {
        size_t drop = s->tail_len + n - TAIL_SIZE;
        memmove(s->tail, s->tail + drop, s->tail_len - drop);
        s->tail_len -= drop;
    }
    memcpy(s->tail + s->tail_len, data, n);
    s->tail_len += n;
}

/* Reads what the job wrote on stderr so far; closes the pipe at EOF. */
static void drain(batch_slot *s)
{
    char buf[4096];
    while (s->err_fd >= 0) {
        ssize_t n = read(s->err_fd, buf, sizeof buf);
        if (n > 0) {
            tail_append(s, buf, (size_t)n);
            continue;
        }
        if (n < 0 && errno == EINTR)
            continue;
        if (n == 0 || errno != EAGAIN) {
            close(s->err_fd);
            s->err_fd = -1;
        }
        break;
    }
}

static void last_line(const batch_slot *s, char *out, size_t size)
{
    size_t end = s->tail_len;
    while (end > 0 && (s->tail[end - 1] == '\n' || s->tail[end - 1] == '\r' || s->tail[end - 1] == ' '))
        end--;
    size_t begin = end;
    while (begin > 0 && s->tail[begin - 1] != '\n')
        begin--;
    size_t n = end - begin < size - 1 ? end - begin : size - 1;
    memcpy(out, s->tail + begin, n);
    out[n] = '\0';
    for (size_t i = 0; i < n; i++) /* a progress bar's carriage returns, escapes: one printable line */
        if ((unsigned char)out[i] < 0x20)
            out[i] = ' ';
}

static void finish(batch_pool *pool, batch_slot *s, batch_result *done)
{
    kill(-s->pid, SIGKILL); /* anything the job left running in its group */
    int status = 0;
    while (waitpid(s->pid, &status, 0) < 0 && errno == EINTR)
        ;
    drain(s);
    if (s->err_fd >= 0)
        close(s->err_fd);
    memset(done, 0, sizeof *done);
    done->index = s->index;
    done->seconds = geo_wall_seconds() - s->started;
    last_line(s, done->message, sizeof done->message);
    if (s->timed_out) {
        done->outcome = BATCH_TIMED_OUT;
        done->code = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    } else if (WIFSIGNALED(status)) {
        done->outcome = BATCH_SIGNALLED;
        done->code = WTERMSIG(status);
    } else if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        done->outcome = BATCH_DONE;
    } else {
        done->outcome = BATCH_EXITED;
        done->code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }
    s->pid = 0;
    s->err_fd = -1;
    pool->running--;
}

bool batch_pool_wait(batch_pool *pool, double max_wait, batch_result *done)
{
    double until = geo_wall_seconds() + max_wait;
    for (;;) {
        double now = geo_wall_seconds();
        double wait = until - now;
        bool unreaped_eof = false;
        struct pollfd fds[256];
        batch_slot *owner[256];
        nfds_t nfds = 0;
        for (size_t i = 0; i < pool->size; i++) {
            batch_slot *s = &pool->slots[i];
            if (!s->pid)
                continue;
            /* looked at without reaping, so the group (whose leader is still
             * a zombie) cannot be a new process's when finish() kills it */
            siginfo_t info;
            info.si_pid = 0;
            if (waitid(P_PID, (id_t)s->pid, &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == s->pid) {
                finish(pool, s, done);
                return true;
            }
            if (pool->limits.timeout > 0) {
                double age = now - s->started;
                if (!s->term_sent && age >= pool->limits.timeout) {
                    s->timed_out = true;
                    s->term_sent = now;
                    kill(-s->pid, SIGTERM);
                } else if (s->term_sent && now - s->term_sent >= BATCH_KILL_GRACE_SECONDS) {
                    kill(-s->pid, SIGKILL);
                }
                double next = s->term_sent ? s->term_sent + BATCH_KILL_GRACE_SECONDS - now
                                           : pool->limits.timeout - age;
                if (next < wait)
                    wait = next;
            }
            if (s->err_fd < 0)
                unreaped_eof = true;
            else if (nfds < 256) {
                fds[nfds] = (struct pollfd){.fd = s->err_fd, .events = POLLIN};
                owner[nfds++] = s;
            }
        }
        if (pool->running == 0 || now >= until)
            return false;
        /* a job that closed its stderr is about to be reaped; a pool of more
         * than 256 jobs polls the rest */
        if ((unreaped_eof || pool->running > nfds) && wait > 0.002)
            wait = 0.002;
        if (wait < 0)
            wait = 0;
        int ms = (int)(wait * 1000.0) + 1;
        int n = poll(fds, nfds, ms);
        if (n > 0)
            for (nfds_t i = 0; i < nfds; i++)
                if (fds[i].revents)
                    drain(owner[i]);
    }
}
