/*
 * commands.h - the polyhit CLI's subcommands. Each lives in its own cmd_<name>.c
 * and returns the process exit status (0 success, 1 failure, 2 usage error).
 * The CLI is the only part of polyhit that prints.
 */
#ifndef PH_TOOL_COMMANDS_H
#define PH_TOOL_COMMANDS_H

typedef int (*ph_tool_command_fn)(int argc, char **argv);

typedef struct ph_tool_command {
    const char        *name;    /* the word after "polyhit" */
    ph_tool_command_fn run;     /* argv[0] is the command name */
    const char        *summary; /* one line for `polyhit --help` */
} ph_tool_command;

/* The table, terminated by a NULL name (commands.c). */
extern const ph_tool_command ph_tool_commands[];

/* The subcommands (cmd_<name>.c). */
int ph_cmd_hit(int argc, char **argv);       /* polyhit hit: the lecture's steps for one ray, one polygon */
int ph_cmd_info(int argc, char **argv);      /* polyhit info: what a mesh holds and what is wrong with it */
int ph_cmd_rays(int argc, char **argv);      /* polyhit rays: reproducible ray sets */
int ph_cmd_trace(int argc, char **argv);     /* polyhit trace: batch queries on ray files */
int ph_cmd_inside(int argc, char **argv);    /* polyhit inside: point-in-solid tests */
int ph_cmd_render(int argc, char **argv);    /* polyhit render: pictures of what the intersections compute */
int ph_cmd_subdivide(int argc, char **argv); /* polyhit subdivide: midpoint subdivision */

#endif /* PH_TOOL_COMMANDS_H */
