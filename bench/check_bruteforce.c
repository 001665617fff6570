/*
 * check_bruteforce.c - checks a hit file written by `polyhit trace` against a
 * brute-force search over every face of the mesh with the same watertight
 * kernel (so any difference is the BVH's: a culled box or a wrong order).
 *
 *   check_bruteforce MESH RAYS HITS [--rule evenodd|nonzero]
 *
 * Prints the number of rays, hits, and mismatches (face or t differing), and
 * exits 1 if there is any mismatch. Runs over all cores with OpenMP.
 */
#include <polyhit/polyhit.h>

#include "geom/internal.h"
#include "geom/ray_space.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: check_bruteforce MESH RAYS HITS [--rule evenodd|nonzero]\n");
        return 2;
    }
    ph_fill_rule rule = (argc > 5 && !strcmp(argv[4], "--rule") && !strcmp(argv[5], "nonzero"))
                            ? PH_RULE_NONZERO : PH_RULE_EVEN_ODD;
    ph_error err = { 0 };
    char msg[600];
    ph_mesh mesh;
    ph_ray *rays = NULL;
    ph_hit_record *hits = NULL;
    size_t nr = 0, nh = 0;
    if (ph_mesh_load_file(argv[1], NULL, &mesh, &err) != PH_OK ||
        ph_rays_read_file(argv[2], NULL, &rays, &nr, &err) != PH_OK ||
        ph_hits_read_file(argv[3], NULL, &hits, &nh, &err) != PH_OK) {
        fprintf(stderr, "check_bruteforce: %s\n", ph_error_format(&err, msg, sizeof msg));
        return 1;
    }
    if (nr != nh) {
        fprintf(stderr, "check_bruteforce: %zu rays but %zu hits\n", nr, nh);
        return 1;
    }
    /* Faces the scene skips (zero area) are skipped here too. */
    unsigned char *usable = malloc(mesh.face_count);
    for (size_t f = 0; f < mesh.face_count; f++) {
        const uint32_t b = mesh.face_offsets[f];
        usable[f] = !ph__polygon_has_zero_area_indexed(mesh.positions, mesh.corner_vertex + b,
                                                       mesh.face_offsets[f + 1] - b, NULL);
    }
    long long mismatches = 0, hit_count = 0;
#pragma omp parallel for schedule(dynamic, 256) reduction(+ : mismatches, hit_count)
    for (long long i = 0; i < (long long)nr; i++) {
        ph_rs_ray rs;
        float best_t = INFINITY;
        uint32_t best_f = PH_FACE_NONE;
        if (ph__rs_setup(&rays[i], &rs)) {
            for (size_t f = 0; f < mesh.face_count; f++) {
                if (!usable[f])
                    continue;
                const uint32_t b = mesh.face_offsets[f];
                ph_ray_space_hit h;
                if (ph__rs_polygon(&rs, mesh.positions, mesh.corner_vertex + b, mesh.face_offsets[f + 1] - b,
                                   rule, &h) && h.t < best_t) {
                    best_t = h.t;
                    best_f = (uint32_t)f;
                }
            }
        }
        hit_count += best_f != PH_FACE_NONE;
        const ph_hit_record *r = &hits[i];
        if (r->face != best_f || (best_f != PH_FACE_NONE && r->t != best_t)) {
            mismatches++;
            if (mismatches <= 10)
#pragma omp critical
                fprintf(stderr, "ray %lld: trace face %u t %.9g, brute force face %u t %.9g\n", i,
                        (unsigned)r->face, (double)r->t, (unsigned)best_f, (double)best_t);
        }
    }
    printf("rays=%zu hits=%lld mismatches=%lld\n", nr, hit_count, mismatches);
    free(usable);
    ph_mesh_destroy(&mesh);
    ph_array_free(NULL, rays, nr * sizeof *rays);
    ph_array_free(NULL, hits, nh * sizeof *hits);
    return mismatches ? 1 : 0;
}
