/*
 * cmd_rays.c - `polyhit rays MESH --kind K -n N -o RAYS`: reproducible ray sets.
 */
#include "cli.h"
#include "commands.h"

#include <polyhit/raygen.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PH_RAYS_MAX ((uint64_t)1 << 32) /* rays in one file (128 GiB): a sanity limit */

static const char *const rays_help =
    "usage: polyhit rays MESH --kind primary|random|diffuse -n N [--seed S] [--threads T]\n"
    "                    -o RAYS\n"
    "\n"
    "Writes N rays for MESH to RAYS (binary, or text when the name ends in .txt;\n"
    "see docs/formats.md). The same arguments always give the same rays.\n"
    "  primary  a pinhole camera framing the mesh, one jittered ray a pixel of a\n"
    "           square image, row by row\n"
    "  random   from random points on a sphere around the mesh towards random\n"
    "           points in its bounding box\n"
    "  diffuse  cosine-weighted bounces from the hits of primary rays\n"
    "  -n N          number of rays (1 to 2^32)\n"
    "  -o RAYS       output file (also --output)\n"
    "  --seed S      random seed (default 1)\n"
    "  --threads T   threads for tracing the primary rays of diffuse sets\n"
    "                (default: all cores); the file does not depend on T\n"
    "\n"
    "Exit status: 0 written, 1 the mesh cannot be read or RAYS cannot be written,\n"
    "2 bad arguments.\n";

int ph_cmd_rays(int argc, char **argv)
{
    const char *mesh_path = NULL, *out_path = NULL, *val;
    bool bad = false, have_kind = false, have_n = false;
    ph_ray_kind kind = PH_RAYS_PRIMARY;
    uint64_t n = 0, seed = 1;
    int threads = 0;
    for (int i = 1; i < argc && !bad; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(rays_help, stdout);
            return 0;
        } else if (cli_opt(argc, argv, &i, "--kind", &val, &bad, "rays")) {
            if (bad) break;
            have_kind = true;
            if (!strcmp(val, "primary")) kind = PH_RAYS_PRIMARY;
            else if (!strcmp(val, "random")) kind = PH_RAYS_RANDOM;
            else if (!strcmp(val, "diffuse")) kind = PH_RAYS_DIFFUSE;
            else {
                cli_error("rays", "--kind: '%s' is not primary, random or diffuse", val);
                bad = true;
            }
        } else if (cli_opt(argc, argv, &i, "-n", &val, &bad, "rays")) {
            bad = bad || !cli_parse_u64("rays", "-n", val, 1, PH_RAYS_MAX, &n);
            have_n = true;
        } else if (cli_opt(argc, argv, &i, "--seed", &val, &bad, "rays")) {
            bad = bad || !cli_parse_u64("rays", "--seed", val, 0, UINT64_MAX, &seed);
        } else if (cli_opt(argc, argv, &i, "--threads", &val, &bad, "rays")) {
            bad = bad || !cli_parse_int("rays", "--threads", val, 1, 4096, &threads);
        } else if (cli_opt(argc, argv, &i, "-o", &val, &bad, "rays") ||
                   cli_opt(argc, argv, &i, "--output", &val, &bad, "rays")) {
            out_path = val;
        } else if (argv[i][0] == '-' && argv[i][1]) {
            cli_error("rays", "unknown option '%s' (see polyhit rays --help)", argv[i]);
            return 2;
        } else if (!mesh_path) {
            mesh_path = argv[i];
        } else {
            cli_error("rays", "unexpected argument '%s'", argv[i]);
            return 2;
        }
    }
    if (bad)
        return 2;
    if (!mesh_path || !out_path || !have_kind || !have_n) {
        cli_error("rays", "needs MESH, --kind, -n and -o (see polyhit rays --help)");
        return 2;
    }
    ph_mesh mesh;
    if (!cli_load_mesh("rays", mesh_path, &mesh))
        return 1;
    ph_scene *scene = NULL;
    if (kind == PH_RAYS_DIFFUSE && !cli_make_scene("rays", &mesh, PH_RULE_EVEN_ODD, PH_BUILD_QUALITY_DEFAULT, threads, &scene, NULL)) {
        ph_mesh_destroy(&mesh);
        return 1;
    }
    int rc = 0;
    ph_ray *rays = malloc((size_t)n * sizeof *rays);
    ph_error err = { 0 };
    if (!rays) {
        cli_error("rays", "out of memory for %llu rays", (unsigned long long)n);
        rc = 1;
    } else if (ph_rays_generate(kind, scene, cli_mesh_bounds(&mesh), (size_t)n, seed, rays, threads, &err) != PH_OK ||
               ph_rays_write_file(out_path, rays, (size_t)n, &err) != PH_OK) {
        cli_error_record("rays", &err);
        rc = 1;
    }
    free(rays);
    ph_scene_destroy(scene);
    ph_mesh_destroy(&mesh);
    return rc;
}
