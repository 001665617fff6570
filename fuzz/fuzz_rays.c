/*
 * fuzz_rays.c - libFuzzer target for ph_rays_parse in both forms (the input is
 * parsed as binary and as text), and the parsed rays traced against a small
 * closed scene: any ray a file can hold (NaN, inf, zero direction, tmin >
 * tmax) must give a clean answer, the one a brute-force loop over the faces
 * gives.
 */
#include "fuzz_common.h"

/* An octahedron: closed, so a ray from inside crosses it an odd number of times. */
static ph_mesh octahedron_mesh(void)
{
    static const float pos[] = { 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1 };
    static const uint32_t idx[] = { 0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4,
                                    2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5 };
    static const uint32_t off[] = { 0, 3, 6, 9, 12, 15, 18, 21, 24 };
    ph_mesh m;
    memset(&m, 0, sizeof m);
    m.vertex_count = 6;
    m.positions = (float *)pos;
    m.face_count = 8;
    m.face_offsets = (uint32_t *)off;
    m.corner_count = 24;
    m.corner_vertex = (uint32_t *)idx;
    return m;
}

static ph_scene *octahedron(const ph_mesh *m)
{
    ph_scene *s = NULL;
    if (ph_scene_create(NULL, &s, NULL) != PH_OK)
        return NULL;
    if (ph_scene_add_mesh(s, m, NULL, NULL) != PH_OK || ph_scene_commit(s, NULL) != PH_OK) {
        ph_scene_destroy(s);
        return NULL;
    }
    return s;
}

#define FUZZ_MAX_TRACED 256

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const ph_mesh mesh = octahedron_mesh();
    ph_scene *scene = octahedron(&mesh);
    FUZZ_ASSERT(scene != NULL);
    for (int form = 0; form < 2; form++) {
        ph_ray *rays = NULL;
        size_t n = 0;
        ph_error err;
        memset(&err, 0, sizeof err);
        const ph_status st = ph_rays_parse(data, size, form ? PH_FORM_TEXT : PH_FORM_BINARY,
                                           "fuzz", NULL, &rays, &n, &err);
        if (st != PH_OK) {
            FUZZ_ASSERT(err.status == st && err.message[0]);
            continue;
        }
        ph_hit hits[8];
        for (size_t i = 0; i < n && i < FUZZ_MAX_TRACED; i++) {
            ph_hit h;
            const bool hit = ph_scene_intersect(scene, &rays[i], &h);
            FUZZ_ASSERT(hit == ph_scene_occluded(scene, &rays[i]));
            FUZZ_ASSERT((ph_scene_intersect_all(scene, &rays[i], hits, 8, NULL) > 0) == hit);
            if (hit)
                FUZZ_ASSERT(h.t >= rays[i].tmin && h.t <= rays[i].tmax && h.face_id < 8);
            fuzz_brute_ray(scene, &mesh, &rays[i]);
        }
        ph_array_free(NULL, rays, n * sizeof(ph_ray));
    }
    ph_scene_destroy(scene);
    return 0;
}
