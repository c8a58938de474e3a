/* `geo SUBCOMMAND [options] INPUT... -o OUTPUT` */
#define _POSIX_C_SOURCE 200809L
#include <getopt.h>
#include <stdio.h>
#include <string.h>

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
            "\nInput '-' reads stdin and '-o -' writes stdout (give --format).\n"
            "Exit codes: 0 ok, 1 bad input data, 2 usage error, 3 I/O error, 4 unsupported.\n");
}

int main(int argc, char **argv)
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
