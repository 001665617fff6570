/*
 * trace_mesh.c - load a mesh, put it in a scene, trace rays, read the hits.
 *   trace_mesh MESH [N]
 */
#include <polyhit/polyhit.h>

#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: trace_mesh MESH [N]\n");
        return 2;
    }
    size_t n = argc > 2 ? (size_t)strtoul(argv[2], NULL, 10) : 1000;
    ph_error err = { 0 };
    char msg[600];
    ph_mesh mesh;
    ph_scene *scene = NULL;
    if (ph_mesh_load_file(argv[1], NULL, &mesh, &err) != PH_OK ||     /* OBJ, OFF, PLY or STL */
        ph_scene_create(NULL, &scene, &err) != PH_OK ||                /* defaults: even-odd rule */
        ph_scene_add_mesh(scene, &mesh, NULL, &err) != PH_OK ||        /* the scene copies the mesh */
        ph_scene_commit(scene, &err) != PH_OK) {                       /* builds the BVH */
        fprintf(stderr, "trace_mesh: %s\n", ph_error_format(&err, msg, sizeof msg));
        ph_scene_destroy(scene);
        ph_mesh_destroy(&mesh);
        return 1;
    }
    ph_mesh_report report;
    ph_mesh_analyze(&mesh, 0.0f, &report, NULL);
    ph_ray *rays = malloc(n * sizeof *rays);
    ph_hit *hits = malloc(n * sizeof *hits);
    if (!rays || !hits ||
        ph_rays_generate(PH_RAYS_RANDOM, NULL, report.bounds, n, 1, rays, 0, &err) != PH_OK) {
        fprintf(stderr, "trace_mesh: cannot make rays\n");
        return 1;
    }
    ph_scene_intersect_batch(scene, rays, n, hits, 0);                 /* all cores */
    size_t hit = 0, front = 0;
    for (size_t i = 0; i < n; i++) {
        if (hits[i].face_id == PH_INDEX_NONE)
            continue;
        hit++;
        front += hits[i].winding > 0;
    }
    printf("%zu of %zu rays hit, %zu on a front face\n", hit, n, front);
    if (hit) {
        for (size_t i = 0; i < n; i++)
            if (hits[i].face_id != PH_INDEX_NONE) {
                printf("ray %zu: face %u at t = %g, u = %g, v = %g\n", i, hits[i].face_id,
                       (double)hits[i].t, (double)hits[i].u, (double)hits[i].v);
                break;
            }
    }
    free(rays);
    free(hits);
    ph_scene_destroy(scene);
    ph_mesh_destroy(&mesh);
    return 0;
}
