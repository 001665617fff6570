/*
 * commands.c - the table of subcommands.
 */
#include "commands.h"

#include <stddef.h>

const ph_tool_command ph_tool_commands[] = {
    { NULL, NULL, NULL }
};
