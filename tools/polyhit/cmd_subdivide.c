/*
 * cmd_subdivide.c - `polyhit subdivide MESH --levels L -o OUT.off`: midpoint
 * subdivision, for making large benchmark meshes.
 */
#include "cli.h"
#include "commands.h"

#include <stdio.h>
#include <string.h>

static const char *const subdivide_help =
    "usage: polyhit subdivide MESH [--levels L] -o OUT.off\n"
    "\n"
    "Midpoint subdivision L times (default 1, at most 8): every triangle becomes 4,\n"
    "every face of n > 3 vertices becomes n quads. The surface does not move and\n"
    "edge midpoints are shared, so closed meshes stay closed. Writes OFF (positions\n"
    "and faces only).\n";

int ph_cmd_subdivide(int argc, char **argv)
{
    const char *mesh_path = NULL, *out_path = NULL, *val;
    bool bad = false;
    int levels = 1;
    for (int i = 1; i < argc && !bad; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(subdivide_help, stdout);
            return 0;
        } else if (cli_opt(argc, argv, &i, "--levels", &val, &bad, "subdivide")) {
            bad = bad || !cli_parse_int("subdivide", "--levels", val, 1, 8, &levels);
        } else if (cli_opt(argc, argv, &i, "-o", &val, &bad, "subdivide") ||
                   cli_opt(argc, argv, &i, "--output", &val, &bad, "subdivide")) {
            out_path = val;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            cli_error("subdivide", "unknown option '%s' (see polyhit subdivide --help)", argv[i]);
            return 2;
        } else if (!mesh_path) {
            mesh_path = argv[i];
        } else {
            cli_error("subdivide", "unexpected argument '%s'", argv[i]);
            return 2;
        }
    }
    if (bad)
        return 2;
    if (!mesh_path || !out_path) {
        cli_error("subdivide", "needs MESH and -o OUT.off (see polyhit subdivide --help)");
        return 2;
    }
    ph_mesh mesh, fine;
    if (!cli_load_mesh("subdivide", mesh_path, &mesh))
        return 1;
    ph_error err = { 0 };
    int rc = 0;
    if (ph_mesh_subdivide_midpoint(&mesh, (unsigned)levels, &fine, &err) != PH_OK) {
        cli_error_record("subdivide", &err);
        rc = 1;
    } else {
        if (ph_mesh_write_off(out_path, &fine, &err) != PH_OK) {
            cli_error_record("subdivide", &err);
            rc = 1;
        }
        ph_mesh_destroy(&fine);
    }
    ph_mesh_destroy(&mesh);
    return rc;
}
