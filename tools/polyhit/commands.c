/*
 * commands.c - the table of subcommands.
 */
#include "commands.h"

#include <stddef.h>

const ph_tool_command ph_tool_commands[] = {
    { "hit", ph_cmd_hit, "the lecture's steps for one ray and one polygon, printed" },
    { NULL, NULL, NULL }
};
