/*
 * cmd_inside.c - `polyhit inside MESH POINTS -o OUT`: point-in-solid tests for
 * a points file by crossing parity or winding number along a fixed ray
 * (ph_scene_contains_batch; docs/inside.md).
 */
#include "cli.h"
#include "commands.h"

#include <polyhit/analysis.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const inside_help =
    "usage: polyhit inside MESH POINTS -o OUT [--rule parity|winding] [--threads N]\n"
    "                      [--stats]\n"
    "\n"
    "Tells for every point of POINTS whether it is inside the closed mesh MESH and\n"
    "writes one byte a point to OUT, in the points' order: 1 inside, 0 outside.\n"
    "POINTS: 12 bytes a point (float32 x y z, little-endian), or text \"x y z\" a line\n"
    "when the name ends in .txt; OUT is text (one 0 or 1 a line) when its name ends\n"
    "in .txt (docs/formats.md).\n"
    "\n"
    "  --rule R     parity (default): inside iff the ray from the point crosses the\n"
    "               surface an odd number of times; winding: inside iff the winding\n"
    "               number is non-zero (nested or overlapping closed meshes)\n"
    "  --threads N  worker threads (default: all cores); the output does not depend on N\n"
    "  --stats      print one line: points= inside= ms= mpoints=\n"
    "\n"
    "A point exactly on the surface counts as inside where the fixed ray direction\n"
    "(1, sqrt 2, sqrt 3) / sqrt 6 leaves the solid and outside where it enters it\n"
    "(docs/inside.md). A mesh that is not closed gets a warning: its answers are\n"
    "not a property of the points.\n";

static bool parse_inside_rule(const char *s, ph_inside_rule *rule)
{
    if (!strcmp(s, "parity") || !strcmp(s, "evenodd") || !strcmp(s, "even-odd")) {
        *rule = PH_INSIDE_PARITY;
        return true;
    }
    if (!strcmp(s, "winding") || !strcmp(s, "nonzero")) {
        *rule = PH_INSIDE_WINDING;
        return true;
    }
    cli_error("inside", "unknown rule '%s' (parity or winding)", s);
    return false;
}

int ph_cmd_inside(int argc, char **argv)
{
    const char *mesh_path = NULL, *points_path = NULL, *out_path = NULL, *val;
    bool stats = false, bad = false;
    ph_inside_rule rule = PH_INSIDE_PARITY;
    int threads = 0;
    for (int i = 1; i < argc && !bad; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(inside_help, stdout);
            return 0;
        } else if (!strcmp(argv[i], "--stats")) {
            stats = true;
        } else if (cli_opt(argc, argv, &i, "-o", &val, &bad, "inside") ||
                   cli_opt(argc, argv, &i, "--output", &val, &bad, "inside")) {
            out_path = val;
        } else if (cli_opt(argc, argv, &i, "--rule", &val, &bad, "inside")) {
            bad = bad || !parse_inside_rule(val, &rule);
        } else if (cli_opt(argc, argv, &i, "--threads", &val, &bad, "inside")) {
            bad = bad || !cli_parse_int("inside", "--threads", val, 1, 4096, &threads);
        } else if (argv[i][0] == '-' && argv[i][1]) {
            cli_error("inside", "unknown option '%s' (see polyhit inside --help)", argv[i]);
            return 2;
        } else if (!mesh_path) {
            mesh_path = argv[i];
        } else if (!points_path) {
            points_path = argv[i];
        } else {
            cli_error("inside", "unexpected argument '%s'", argv[i]);
            return 2;
        }
    }
    if (bad)
        return 2;
    if (!mesh_path || !points_path || !out_path) {
        cli_error("inside", "needs MESH, POINTS and -o OUT (see polyhit inside --help)");
        return 2;
    }
    ph_error err = { 0 };
    ph_vec3 *points = NULL;
    size_t n = 0;
    if (ph_points_read_file(points_path, NULL, &points, &n, &err) != PH_OK) {
        cli_error_record("inside", &err);
        return 1;
    }
    ph_mesh mesh;
    if (!cli_load_mesh("inside", mesh_path, &mesh)) {
        ph_array_free(NULL, points, n * sizeof *points);
        return 1;
    }
    ph_mesh_report report;
    if (ph_mesh_analyze(&mesh, 0.0f, &report, &err) != PH_OK) {
        cli_error_record("inside", &err);
        ph_mesh_destroy(&mesh);
        ph_array_free(NULL, points, n * sizeof *points);
        return 1;
    }
    if (!report.closed) {
        fprintf(stderr, "polyhit inside: warning: %s is not closed (%zu open edges", mesh_path,
                report.open_edges);
        if (report.nonmanifold_edges)
            fprintf(stderr, ", %zu non-manifold", report.nonmanifold_edges);
        if (report.misoriented_edges)
            fprintf(stderr, ", %zu misoriented", report.misoriented_edges);
        if (report.face_count == 0)
            fprintf(stderr, ", no faces");
        fprintf(stderr, "): containment is not meaningful\n");
    }
    ph_scene *scene;
    if (!cli_make_scene("inside", &mesh, PH_RULE_EVEN_ODD, PH_BUILD_QUALITY_DEFAULT, threads, &scene, NULL)) {
        ph_mesh_destroy(&mesh);
        ph_array_free(NULL, points, n * sizeof *points);
        return 1;
    }
    int rc = 0;
    uint8_t *inside = n ? malloc(n) : NULL;
    if (n && !inside) {
        cli_error("inside", "out of memory for %zu results", n);
        rc = 1;
    } else {
        const double t0 = cli_now_ms();
        ph_scene_contains_batch(scene, points, n, rule, inside, threads);
        const double ms = cli_now_ms() - t0;
        size_t in = 0;
        for (size_t i = 0; i < n; i++)
            in += inside[i];
        if (ph_bytes_write_file(out_path, inside, n, &err) != PH_OK) {
            cli_error_record("inside", &err);
            rc = 1;
        } else if (stats) {
            printf("points=%zu inside=%zu ms=%.3f mpoints=%.3f\n", n, in, ms,
                   ms > 0 ? (double)n / (ms * 1e3) : 0.0);
        }
    }
    free(inside);
    ph_scene_destroy(scene);
    ph_mesh_destroy(&mesh);
    ph_array_free(NULL, points, n * sizeof *points);
    return rc;
}
