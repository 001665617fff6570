/*
 * cli.h - what the subcommands share: option parsing, number parsing with full
 * validation, error messages, loading a mesh into a scene.
 */
#ifndef PH_TOOL_CLI_H
#define PH_TOOL_CLI_H

#include <polyhit/polyhit.h>
#include <polyhit/scene.h>

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* Prints "polyhit CMD: message" and a newline to stderr. */
void cli_error(const char *cmd, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Prints an error record as "polyhit CMD: file:line: message". */
void cli_error_record(const char *cmd, const ph_error *err);

/* Option scanning: `--name value` or `--name=value`. cli_opt returns true when
 * argv[*i] is the option `name`, stores its value in *value and advances *i past
 * it; a missing value is a usage error reported here (*bad set). */
bool cli_opt(int argc, char **argv, int *i, const char *name, const char **value, bool *bad,
             const char *cmd);

/* Whole-string number parsers: false (and a message naming `what`) when the
 * text is not a number, has trailing characters, or is out of [lo, hi]. */
bool cli_parse_u64(const char *cmd, const char *what, const char *s, uint64_t lo, uint64_t hi,
                   uint64_t *out);
bool cli_parse_int(const char *cmd, const char *what, const char *s, int lo, int hi, int *out);
bool cli_parse_float(const char *cmd, const char *what, const char *s, float *out);
/* n floats separated by spaces or commas, e.g. "0 1 2". */
bool cli_parse_floats(const char *cmd, const char *what, const char *s, float *out, int n);

/* "evenodd" / "even-odd" / "nonzero". */
bool cli_parse_rule(const char *cmd, const char *s, ph_fill_rule *rule);

/* "fast" / "default" / "high" (ph_build_quality). */
bool cli_parse_quality(const char *cmd, const char *s, ph_build_quality *quality);

/* Loads a mesh file; on failure (or for a mesh without faces) prints one error
 * line and returns false. */
bool cli_load_mesh(const char *cmd, const char *path, ph_mesh *mesh);

/* Builds and commits a one-mesh scene; times the build in *build_ms (may be NULL). */
bool cli_make_scene(const char *cmd, const ph_mesh *mesh, ph_fill_rule rule, ph_build_quality quality,
                    int threads, ph_scene **scene, double *build_ms);

/* Monotonic wall-clock time in milliseconds. */
double cli_now_ms(void);

/* The bounding box of the vertices that faces use (empty mesh: unit box). */
ph_aabb cli_mesh_bounds(const ph_mesh *mesh);

#endif /* PH_TOOL_CLI_H */
