/* `geo SUBCOMMAND [options] INPUT... -o OUTPUT` */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <getopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "geo/core.h"

#define GEO_CLI_COMMAND(name) extern const geo_cli_command geo_cli_cmd_##name;
#include "commands.inc"
#undef GEO_CLI_COMMAND

static const geo_cli_command *const commands[] = {
#define GEO_CLI_COMMAND(name) &geo_cli_cmd_##name,
#include "commands.inc"
#undef GEO_CLI_COMMAND
};
static const size_t command_count = sizeof commands / sizeof commands[0];

/* `geo demo` runs every command's demo hook; it finds them here. */
const geo_cli_command *const *cli_commands(size_t *count)
{
    *count = command_count;
    return commands;
}

/* The temporary file of the write in progress, for the signal handler. The
 * hook runs with the signals blocked, so the handler never sees half a name. */
static char temp_file[4096];
static volatile sig_atomic_t temp_file_set;
static const int cleanup_signals[] = {SIGINT, SIGTERM, SIGHUP};

void cli_track_temp_file(void *user, const char *temp_path)
{
    (void)user;
    sigset_t block, old;
    sigemptyset(&block);
    for (size_t i = 0; i < sizeof cleanup_signals / sizeof cleanup_signals[0]; i++)
        sigaddset(&block, cleanup_signals[i]);
    sigprocmask(SIG_BLOCK, &block, &old);
    size_t len = temp_path ? strlen(temp_path) : 0;
    temp_file_set = 0;
    if (temp_path && len < sizeof temp_file) {
        memcpy(temp_file, temp_path, len + 1);
        temp_file_set = 1;
    }
    sigprocmask(SIG_SETMASK, &old, NULL);
}

static void on_signal(int sig)
{
    if (temp_file_set)
        unlink(temp_file); /* async-signal-safe, as is _exit */
    _exit(128 + sig);
}

static void install_signal_handlers(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    for (size_t i = 0; i < sizeof cleanup_signals / sizeof cleanup_signals[0]; i++)
        sigaddset(&sa.sa_mask, cleanup_signals[i]);
    for (size_t i = 0; i < sizeof cleanup_signals / sizeof cleanup_signals[0]; i++) {
        struct sigaction previous;
        /* a signal the parent set to be ignored (nohup, background jobs) stays ignored */
        if (sigaction(cleanup_signals[i], NULL, &previous) == 0 && previous.sa_handler == SIG_IGN)
            continue;
        sigaction(cleanup_signals[i], &sa, NULL);
    }
}

static void usage(FILE *out)
{
    fprintf(out,
            "Usage: geo SUBCOMMAND [options] INPUT... [-o OUTPUT]\n"
            "       geo SUBCOMMAND --help\n"
            "       geo --version\n\n"
            "Geometry processing and procedural content from the command line.\n\n"
            "Subcommands:\n");
    for (size_t i = 0; i < command_count; i++)
        fprintf(out, "  %-12s %s\n", commands[i]->name, commands[i]->summary);
    fprintf(out,
            "\nOptions spelled the same in every subcommand that takes them:\n"
            CLI_HELP_FROM CLI_HELP_TO
            "  -o, --output OUT   output file ('-' for stdout)\n"
            CLI_HELP_JSON CLI_HELP_QUIET CLI_HELP_MEMORY_LIMIT
            "Input '-' reads stdin (give --from) and '-o -' writes stdout (give --to).\n"
            "Exit codes: 0 ok, 1 bad input data, 2 usage error, 3 I/O error, 4 unsupported.\n");
}

/* Every subcommand writes its reports (--json, info, stdout outputs) through
 * stdio; a write error may only show at the final flush (a full disk, a
 * closed pipe, /dev/full), so it is checked once here, for all of them:
 * data that never arrived is an I/O error, exit 3, not success. */
static int finish_stdout(const char *command, int rc)
{
    bool failed = ferror(stdout) != 0;
    int err = 0;
    errno = 0;
    if (fflush(stdout) != 0) {
        failed = true;
        err = errno;
    }
    if (fclose(stdout) != 0 && !failed) {
        failed = true;
        err = errno;
    }
    if (!failed || rc != CLI_EXIT_OK)
        return rc; /* a failed command has said what went wrong (often this very write) */
    if (err)
        fprintf(stderr, "geo%s%s: error writing standard output: %s\n", command ? " " : "", command ? command : "",
                strerror(err));
    else
        fprintf(stderr, "geo%s%s: error writing standard output\n", command ? " " : "", command ? command : "");
    return CLI_EXIT_IO;
}

static int run(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return CLI_EXIT_USAGE;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return CLI_EXIT_OK;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("geo %s\n", geo_version_string());
        return CLI_EXIT_OK;
    }
    for (size_t i = 0; i < command_count; i++)
        if (strcmp(argv[1], commands[i]->name) == 0) {
            optind = 1; /* each subcommand parses its own options from argv[0] = name */
            return commands[i]->run(argc - 1, argv + 1);
        }
    fprintf(stderr, "geo: unknown subcommand '%s'\n\n", argv[1]);
    usage(stderr);
    return CLI_EXIT_USAGE;
}

/* For the tests of `geo batch`, which must see a job crash and no real
 * command crashes on purpose: GEO_TEST_ABORT_ON=WORD aborts a run whose last
 * argument is WORD, before it does anything. */
static void test_abort_hook(int argc, char **argv)
{
    const char *word = getenv("GEO_TEST_ABORT_ON");
    if (word && *word && argc >= 3 && strcmp(argv[argc - 1], word) == 0)
        abort();
}

int main(int argc, char **argv)
{
    test_abort_hook(argc, argv);
    install_signal_handlers();
    int rc = run(argc, argv);
    const char *command = NULL;
    for (size_t i = 0; argc >= 2 && i < command_count; i++)
        if (strcmp(argv[1], commands[i]->name) == 0)
            command = commands[i]->name;
    return finish_stdout(command, rc);
}
