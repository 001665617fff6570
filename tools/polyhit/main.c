/*
 * main.c - polyhit's command-line entry point: dispatches to a subcommand.
 */
#include "commands.h"

#include <polyhit/polyhit.h>

#include <stdio.h>
#include <string.h>

static void usage(FILE *f)
{
    fprintf(f,
            "usage: polyhit COMMAND [OPTIONS]\n"
            "\n"
            "Exact ray-polygon intersection, from the lecture's steps to scenes.\n"
            "\n"
            "commands:\n");
    for (const ph_tool_command *c = ph_tool_commands; c->name; c++)
        fprintf(f, "  %-10s %s\n", c->name, c->summary);
    fprintf(f,
            "\n"
            "Run `polyhit COMMAND --help` for a command's options.\n"
            "  polyhit --version   prints the version\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(cmd, "--version")) {
        printf("polyhit %s\n", ph_version_string());
        return 0;
    }
    for (const ph_tool_command *c = ph_tool_commands; c->name; c++)
        if (!strcmp(cmd, c->name))
            return c->run(argc - 1, argv + 1);
    fprintf(stderr, "polyhit: unknown command '%s' (see polyhit --help)\n", cmd);
    return 2;
}
