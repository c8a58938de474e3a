/* geo demo [-o DIR]: the main job — every subcommand that has a demo writes
 * its examples into DIR, from built-in defaults, and says what it made. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <getopt.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "cli.h"

static void usage(FILE *out)
{
    fprintf(out, "Usage: geo demo [-o DIR]\n\n"
                 "Writes a gallery of generated and processed models into DIR (default: geo-demo)\n"
                 "and prints what each file shows.\n");
}

static int run(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"output", required_argument, 0, 'o'}, {"help", no_argument, 0, 'h'}, {0, 0, 0, 0}};
    const char *dir = "geo-demo";
    int c;
    while ((c = getopt_long(argc, argv, "o:h", longopts, NULL)) != -1) {
        switch (c) {
        case 'o': dir = optarg; break;
        case 'h': usage(stdout); return CLI_EXIT_OK;
        default: return cli_usage_error("demo", "unknown option");
        }
    }
    if (optind != argc)
        return cli_usage_error("demo", "unexpected argument '%s'", argv[optind]);
    if (mkdir(dir, 0755) != 0 && errno != EEXIST) {
        fprintf(stderr, "geo demo: %s: cannot create directory: %s\n", dir, strerror(errno));
        return CLI_EXIT_IO;
    }
    size_t count;
    const geo_cli_command *const *commands = cli_commands(&count);
    int worst = CLI_EXIT_OK, ran = 0;
    printf("geo demo: writing into %s/\n", dir);
    for (size_t i = 0; i < count; i++) {
        if (!commands[i]->demo)
            continue;
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        int rc = commands[i]->demo(dir, stdout);
        clock_gettime(CLOCK_MONOTONIC, &t1);
        double ms = (t1.tv_sec - t0.tv_sec) * 1e3 + (t1.tv_nsec - t0.tv_nsec) / 1e6;
        if (rc) {
            fprintf(stderr, "geo demo: %s example failed (exit %d)\n", commands[i]->name, rc);
            worst = rc;
        } else {
            printf("  (%s: %.0f ms)\n", commands[i]->name, ms);
        }
        ran++;
    }
    printf("geo demo: %d example sets %s\n", ran, worst ? "with failures" : "done");
    return worst;
}

const geo_cli_command geo_cli_cmd_demo = {"demo", "write a gallery of examples into a folder (the main job)",
                                          run, NULL};
