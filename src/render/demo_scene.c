/*
 * demo_scene.c - the built-in scene, generated procedurally. Every face is
 * counter-clockwise seen from the side it shows (the room's walls face
 * inwards), so front/back shading and the winding view are meaningful.
 */
#include "polyhit/render.h"

#include "polyhit/geom.h"

#include "core/internal.h"

#include <math.h>
#include <string.h>

#define PH_PI_F 3.14159265f
#define ROOM_CELLS 8       /* quads along each side of the floor and walls */
#define TORUS_MAJOR 48     /* quads around the torus */
#define TORUS_MINOR 24     /* quads around its tube */

/* A mesh whose arrays are sized up front; faces are appended in order. */
typedef struct fixed_mesh {
    ph_mesh *m;
    size_t v, f, c; /* next vertex, face, corner */
} fixed_mesh;

static bool mesh_alloc(ph_mesh *m, const ph_allocator *a, size_t nv, size_t nf, size_t nc,
                       bool normals, bool uvs, bool vcolors, bool fcolors)
{
    memset(m, 0, sizeof *m);
    if (a)
        m->allocator = *a;
    m->vertex_count = nv;
    m->face_count = nf;
    m->corner_count = nc;
    m->positions = ph__alloc_array(a, 3 * nv, sizeof(float));
    m->face_offsets = ph__alloc_array(a, nf + 1, sizeof(uint32_t));
    m->corner_vertex = ph__alloc_array(a, nc, sizeof(uint32_t));
    bool ok = m->positions && m->face_offsets && m->corner_vertex;
    if (normals) {
        m->normal_count = nv;
        ok = ok && (m->normals = ph__alloc_array(a, 3 * nv, sizeof(float)));
    }
    if (uvs) {
        m->uv_count = nv;
        ok = ok && (m->uvs = ph__alloc_array(a, 2 * nv, sizeof(float)));
    }
    if (vcolors)
        ok = ok && (m->vertex_colors = ph__alloc_array(a, 3 * nv, sizeof(float)));
    if (fcolors)
        ok = ok && (m->face_colors = ph__alloc_array(a, 3 * nf, sizeof(float)));
    if (ok)
        m->face_offsets[0] = 0;
    return ok;
}

static uint32_t add_vertex(fixed_mesh *fm, ph_vec3 p)
{
    float *d = fm->m->positions + 3 * fm->v;
    d[0] = p.x; d[1] = p.y; d[2] = p.z;
    return (uint32_t)fm->v++;
}

static void add_face(fixed_mesh *fm, const uint32_t *idx, size_t n, const float *rgb)
{
    for (size_t i = 0; i < n; i++)
        fm->m->corner_vertex[fm->c++] = idx[i];
    if (rgb && fm->m->face_colors)
        memcpy(fm->m->face_colors + 3 * fm->f, rgb, 3 * sizeof(float));
    fm->m->face_offsets[++fm->f] = (uint32_t)fm->c;
}

/* A grid of quads spanning origin + [0,1]^2 (u, v), counter-clockwise about
 * cross(u, v); two alternating colours. */
static void add_grid(fixed_mesh *fm, ph_vec3 origin, ph_vec3 u, ph_vec3 v, const float *c0,
                     const float *c1)
{
    const uint32_t base = (uint32_t)fm->v;
    for (int j = 0; j <= ROOM_CELLS; j++)
        for (int i = 0; i <= ROOM_CELLS; i++)
            add_vertex(fm, ph_vec3_add(origin, ph_vec3_add(ph_vec3_scale(u, (float)i / ROOM_CELLS),
                                                           ph_vec3_scale(v, (float)j / ROOM_CELLS))));
    for (int j = 0; j < ROOM_CELLS; j++)
        for (int i = 0; i < ROOM_CELLS; i++) {
            const uint32_t a = base + (uint32_t)(j * (ROOM_CELLS + 1) + i);
            const uint32_t q[4] = { a, a + 1, a + ROOM_CELLS + 2, a + ROOM_CELLS + 1 };
            add_face(fm, q, 4, ((i + j) & 1) ? c1 : c0);
        }
}

static bool build_room(ph_mesh *m, const ph_allocator *a)
{
    const size_t grids = 4, nv = grids * (ROOM_CELLS + 1) * (ROOM_CELLS + 1);
    const size_t nf = grids * ROOM_CELLS * ROOM_CELLS;
    if (!mesh_alloc(m, a, nv, nf, 4 * nf, false, false, false, true))
        return false;
    fixed_mesh fm = { m, 0, 0, 0 };
    const float floor0[3] = { 0.75f, 0.75f, 0.72f }, floor1[3] = { 0.45f, 0.45f, 0.43f };
    const float back0[3] = { 0.70f, 0.74f, 0.80f }, back1[3] = { 0.66f, 0.70f, 0.76f };
    const float left0[3] = { 0.72f, 0.22f, 0.18f }, left1[3] = { 0.66f, 0.20f, 0.16f };
    const float right0[3] = { 0.20f, 0.55f, 0.25f }, right1[3] = { 0.18f, 0.50f, 0.22f };
    /* floor y = 0, seen from above: u along +z, v along +x gives normal +y */
    add_grid(&fm, ph_vec3_make(-5, 0, -5), ph_vec3_make(0, 0, 9), ph_vec3_make(10, 0, 0), floor0, floor1);
    /* back wall z = -5, facing +z */
    add_grid(&fm, ph_vec3_make(-5, 0, -5), ph_vec3_make(10, 0, 0), ph_vec3_make(0, 7, 0), back0, back1);
    /* left wall x = -5, facing +x */
    add_grid(&fm, ph_vec3_make(-5, 0, -5), ph_vec3_make(0, 7, 0), ph_vec3_make(0, 0, 9), left0, left1);
    /* right wall x = 5, facing -x */
    add_grid(&fm, ph_vec3_make(5, 0, -5), ph_vec3_make(0, 0, 9), ph_vec3_make(0, 7, 0), right0, right1);
    return true;
}

static bool build_rgb_triangle(ph_mesh *m, const ph_allocator *a)
{
    if (!mesh_alloc(m, a, 3, 1, 3, false, false, true, false))
        return false;
    fixed_mesh fm = { m, 0, 0, 0 };
    const uint32_t t[3] = { add_vertex(&fm, ph_vec3_make(-4.3f, 2.3f, -2.8f)),
                            add_vertex(&fm, ph_vec3_make(-2.3f, 2.3f, -2.8f)),
                            add_vertex(&fm, ph_vec3_make(-3.3f, 4.1f, -2.8f)) };
    add_face(&fm, t, 3, NULL);
    const float rgb[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 }; /* the lecture's slide: red, green, blue */
    memcpy(m->vertex_colors, rgb, sizeof rgb);
    return true;
}

/* A convex pentagon, a non-convex "arrow" polygon and a pentagram, in a row. */
static bool build_polygons(ph_mesh *m, const ph_allocator *a)
{
    if (!mesh_alloc(m, a, 5 + 7 + 5, 3, 5 + 7 + 5, false, false, false, true))
        return false;
    fixed_mesh fm = { m, 0, 0, 0 };
    const float y = 3.2f, z = -2.8f, r = 0.95f;
    uint32_t idx[7];
    for (int i = 0; i < 5; i++) {
        const float t = PH_PI_F / 2 + (float)i * 2 * PH_PI_F / 5;
        idx[i] = add_vertex(&fm, ph_vec3_make(-0.9f + r * cosf(t), y + r * sinf(t), z));
    }
    const float orange[3] = { 0.95f, 0.55f, 0.10f };
    add_face(&fm, idx, 5, orange);
    /* An arrow pointing up: non-convex at the two inner corners. */
    const float ax = 1.5f;
    const float arrow[7][2] = { { 0, 1.0f }, { -0.9f, 0.1f }, { -0.35f, 0.1f }, { -0.35f, -0.95f },
                                { 0.35f, -0.95f }, { 0.35f, 0.1f }, { 0.9f, 0.1f } };
    for (int i = 0; i < 7; i++) /* counter-clockwise from the tip */
        idx[i] = add_vertex(&fm, ph_vec3_make(ax + arrow[i][0] * 0.95f, y + arrow[i][1] * 0.95f, z));
    const float purple[3] = { 0.55f, 0.30f, 0.85f };
    add_face(&fm, idx, 7, purple);
    for (int i = 0; i < 5; i++) { /* every second point of a pentagon: winds twice around the centre */
        const float t = PH_PI_F / 2 + (float)i * 4 * PH_PI_F / 5;
        idx[i] = add_vertex(&fm, ph_vec3_make(3.6f + r * cosf(t), y + r * sinf(t), z));
    }
    const float yellow[3] = { 0.95f, 0.85f, 0.20f };
    add_face(&fm, idx, 5, yellow);
    return true;
}

/* A torus of quads around the y axis, tilted towards the camera, with
 * analytic unit normals and (u, v) in [0, 1]^2 for the checkerboard. */
static bool build_torus(ph_mesh *m, const ph_allocator *a)
{
    const size_t nv = (size_t)(TORUS_MAJOR + 1) * (TORUS_MINOR + 1);
    const size_t nf = (size_t)TORUS_MAJOR * TORUS_MINOR;
    if (!mesh_alloc(m, a, nv, nf, 4 * nf, true, true, false, true))
        return false;
    fixed_mesh fm = { m, 0, 0, 0 };
    const float R = 1.25f, rr = 0.5f, tilt = 0.5f;
    const ph_vec3 centre = ph_vec3_make(0.2f, 1.15f, -0.6f);
    const float ct = cosf(tilt), st = sinf(tilt);
    /* Seams duplicate vertices so that uv runs 0..1 without wrapping. */
    for (int j = 0; j <= TORUS_MINOR; j++) {
        for (int i = 0; i <= TORUS_MAJOR; i++) {
            const float u = (float)i / TORUS_MAJOR, v = (float)j / TORUS_MINOR;
            const float phi = 2 * PH_PI_F * u, th = 2 * PH_PI_F * v;
            const ph_vec3 n0 = ph_vec3_make(cosf(phi) * cosf(th), sinf(th), sinf(phi) * cosf(th));
            const ph_vec3 p0 = ph_vec3_make(cosf(phi) * (R + rr * cosf(th)), rr * sinf(th),
                                            sinf(phi) * (R + rr * cosf(th)));
            /* tilt about the x axis */
            const ph_vec3 p = ph_vec3_make(p0.x, ct * p0.y - st * p0.z, st * p0.y + ct * p0.z);
            const ph_vec3 n = ph_vec3_make(n0.x, ct * n0.y - st * n0.z, st * n0.y + ct * n0.z);
            const uint32_t k = add_vertex(&fm, ph_vec3_add(centre, p));
            memcpy(m->normals + 3 * (size_t)k, &n, sizeof n);
            m->uvs[2 * (size_t)k] = u;
            m->uvs[2 * (size_t)k + 1] = v;
        }
    }
    const float teal[3] = { 0.15f, 0.62f, 0.70f };
    for (int j = 0; j < TORUS_MINOR; j++)
        for (int i = 0; i < TORUS_MAJOR; i++) {
            const uint32_t a0 = (uint32_t)(j * (TORUS_MAJOR + 1) + i);
            const uint32_t b0 = a0 + TORUS_MAJOR + 1;
            /* counter-clockwise seen from outside the tube */
            const uint32_t q[4] = { a0, b0, b0 + 1, a0 + 1 };
            add_face(&fm, q, 4, teal);
        }
    return true;
}

void ph_demo_scene_release(ph_demo_scene *scene)
{
    if (!scene)
        return;
    for (int i = 0; i < PH_DEMO_MESH_COUNT; i++)
        ph_mesh_destroy(&scene->meshes[i]);
    memset(scene, 0, sizeof *scene);
}

ph_status ph_demo_scene_build(ph_demo_scene *out, const ph_allocator *alloc, ph_error *err)
{
    if (!out)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "ph_demo_scene_build: NULL output");
    memset(out, 0, sizeof *out);
    bool ok = build_room(&out->meshes[0], alloc) && build_rgb_triangle(&out->meshes[1], alloc) &&
              build_polygons(&out->meshes[2], alloc) && build_torus(&out->meshes[3], alloc);
    if (!ok) {
        ph_demo_scene_release(out);
        return ph__error_set(err, PH_ERROR_OUT_OF_MEMORY, "out of memory building the demo scene");
    }
    out->names[0] = "room";
    out->names[1] = "rgb-triangle";
    out->names[2] = "polygons";
    out->names[3] = "torus";
    out->camera.eye = ph_vec3_make(0.0f, 3.0f, 9.0f);
    out->camera.look = ph_vec3_make(0.0f, 2.2f, -1.5f);
    out->camera.up = ph_vec3_make(0.0f, 1.0f, 0.0f);
    out->camera.fov_deg = 52.0f;
    out->light = ph_vec3_make(2.5f, 6.2f, 4.0f);
    out->rgb_triangle_centroid = ph_vec3_make(-3.3f, (2.3f + 2.3f + 4.1f) / 3.0f, -2.8f);
    out->pentagram_centre = ph_vec3_make(3.6f, 3.2f, -2.8f);
    return PH_OK;
}
