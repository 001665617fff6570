/*
 * test_mesh_tools.c - the mesh report (degrees, defects, edge topology,
 * closedness), midpoint subdivision, the OFF writer, reproducible ray sets and
 * the pinhole camera.
 */
#define _POSIX_C_SOURCE 200809L
#include "test.h"
#include "scene_meshes.h"

#include <polyhit/polyhit.h>

#include <unistd.h>

/* A closed cube of quads is closed: every edge has one face on each side. */
static void test_report_closed_cube(void)
{
    tm_mesh m;
    tm_cube(&m, 2, 0);
    ph_mesh pm = tm_view(&m);
    ph_mesh_report r;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_mesh_analyze(&pm, 0.0f, &r, &err), PH_OK);
    CHECK_EQ_INT(r.face_count, 24);
    CHECK_EQ_INT(r.faces_by_degree[4], 24);
    CHECK_EQ_INT(r.max_degree, 4);
    CHECK_EQ_INT(r.open_edges, 0);
    CHECK_EQ_INT(r.nonmanifold_edges, 0);
    CHECK_EQ_INT(r.misoriented_edges, 0);
    CHECK_EQ_INT(r.edge_count, 48); /* Euler: V - E + F = 2 with V = 26, F = 24 */
    CHECK(r.closed);
    CHECK_EQ_INT(r.rejected_faces, 0);
    CHECK(r.bounds.lo.x == -r.bounds.hi.x && r.bounds.hi.x > 0 && r.bounds.lo.z == -r.bounds.hi.z);
    tm_free(&m);
}

/* Removing a face opens the mesh; flipping one makes its edges misoriented;
 * a fin on an edge makes it non-manifold; a collinear triangle is rejected. */
static void test_report_defects(void)
{
    tm_mesh m;
    tm_cube(&m, 1, 0);
    ph_mesh pm = tm_view(&m);
    ph_mesh_report r;
    /* open: drop the last face */
    pm.face_count--;
    pm.corner_count = pm.face_offsets[pm.face_count];
    CHECK_EQ_INT(ph_mesh_analyze(&pm, 0.0f, &r, NULL), PH_OK);
    CHECK_EQ_INT(r.open_edges, 4);
    CHECK(!r.closed);
    /* misoriented: reverse face 0 */
    pm = tm_view(&m);
    uint32_t *c = m.idx + m.off[0];
    uint32_t t = c[1];
    c[1] = c[3];
    c[3] = t;
    CHECK_EQ_INT(ph_mesh_analyze(&pm, 0.0f, &r, NULL), PH_OK);
    CHECK_EQ_INT(r.misoriented_edges, 4);
    CHECK_EQ_INT(r.open_edges, 0);
    CHECK(!r.closed);
    c[3] = c[1];
    c[1] = t;
    /* non-manifold: a fin triangle on an existing edge, plus a collinear face */
    uint32_t a = c[0], b = c[1];
    uint32_t apex = tm_vertex(&m, 5, 5, 5);
    tm_tri(&m, a, b, apex);
    uint32_t p = tm_vertex(&m, 0, 0, 9), q = tm_vertex(&m, 0, 0, 10), s = tm_vertex(&m, 0, 0, 11);
    tm_tri(&m, p, q, s);
    pm = tm_view(&m);
    CHECK_EQ_INT(ph_mesh_analyze(&pm, 0.0f, &r, NULL), PH_OK);
    CHECK_EQ_INT(r.nonmanifold_edges, 1);
    CHECK_EQ_INT(r.faces_by_degree[3], 2);
    CHECK_EQ_INT(r.defect_faces[2], 1); /* zero area (bit 2) */
    CHECK_EQ_INT(r.first_defect_face[2], 7);
    CHECK_EQ_INT(r.rejected_faces, 1);
    CHECK(!r.closed);
    /* an out-of-range index is an error naming the corner */
    m.idx[3] = 999;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_mesh_analyze(&pm, 0.0f, &r, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_STR_CONTAINS(err.message, "corner 3: vertex index 999 out of range");
    tm_free(&m);
}

/* Subdivision: 4x triangles and n quads per n-gon a level, the surface area is
 * unchanged, the mesh stays closed, and the OFF writer round-trips it exactly. */
static void test_subdivide(void)
{
    tm_mesh m;
    tm_octa_sphere(&m, 2);
    ph_mesh pm = tm_view(&m);
    ph_mesh_report r0, r2;
    CHECK_EQ_INT(ph_mesh_analyze(&pm, 0.0f, &r0, NULL), PH_OK);
    ph_mesh fine;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_mesh_subdivide_midpoint(&pm, 2, &fine, &err), PH_OK);
    CHECK_EQ_INT(fine.face_count, 16 * pm.face_count);
    CHECK_EQ_INT(ph_mesh_analyze(&fine, 0.0f, &r2, NULL), PH_OK);
    CHECK(r2.closed);
    CHECK_EQ_INT(r2.vertex_count, r2.edge_count - r2.face_count + 2); /* Euler, genus 0 */
    double a0 = 0, a2 = 0;
    for (size_t f = 0; f < pm.face_count; f++) {
        ph_vec3 v[3];
        for (int k = 0; k < 3; k++) memcpy(&v[k], pm.positions + 3 * pm.corner_vertex[pm.face_offsets[f] + (size_t)k], 12);
        a0 += ph_polygon_area(v, 3);
    }
    for (size_t f = 0; f < fine.face_count; f++) {
        ph_vec3 v[3];
        for (int k = 0; k < 3; k++) memcpy(&v[k], fine.positions + 3 * fine.corner_vertex[fine.face_offsets[f] + (size_t)k], 12);
        a2 += ph_polygon_area(v, 3);
    }
    CHECK_NEAR(a2, a0, 1e-4 * a0);
    char dir[] = "/tmp/ph_sub_XXXXXX", path[64];
    CHECK(mkdtemp(dir) != NULL);
    snprintf(path, sizeof path, "%s/fine.off", dir);
    CHECK_EQ_INT(ph_mesh_write_off(path, &fine, &err), PH_OK);
    ph_mesh back;
    CHECK_EQ_INT(ph_mesh_load_file(path, NULL, &back, &err), PH_OK);
    CHECK_EQ_INT(back.vertex_count, fine.vertex_count);
    CHECK_EQ_INT(back.face_count, fine.face_count);
    CHECK(!memcmp(back.positions, fine.positions, fine.vertex_count * 12));
    CHECK(!memcmp(back.corner_vertex, fine.corner_vertex, fine.corner_count * 4));
    ph_mesh_destroy(&back);
    unlink(path);
    rmdir(dir);
    ph_mesh_destroy(&fine);
    /* quads become 4 quads each, and 0 levels is an error */
    tm_mesh q;
    tm_cube(&q, 1, 0);
    ph_mesh pq = tm_view(&q);
    CHECK_EQ_INT(ph_mesh_subdivide_midpoint(&pq, 1, &fine, NULL), PH_OK);
    CHECK_EQ_INT(fine.face_count, 24);
    ph_mesh_report rq;
    CHECK_EQ_INT(ph_mesh_analyze(&fine, 0.0f, &rq, NULL), PH_OK);
    CHECK_EQ_INT(rq.faces_by_degree[4], 24);
    CHECK(rq.closed);
    /* every new vertex is used and every new quad is a clean planar convex face */
    CHECK_EQ_INT(rq.unused_vertices, 0);
    size_t defects = rq.nonconvex_faces;
    for (int k = 0; k < 7; k++) defects += rq.defect_faces[k];
    CHECK_EQ_INT(defects, 0);
    ph_mesh_destroy(&fine);
    CHECK_EQ_INT(ph_mesh_subdivide_midpoint(&pq, 0, &fine, &err), PH_ERROR_INVALID_ARGUMENT);
    tm_free(&q);
    tm_free(&m);
}

/* Ray sets are reproducible bit for bit, depend on the seed, have unit
 * directions, and each kind does what it says. */
static void test_raygen(void)
{
    tm_mesh m;
    tm_uv_sphere(&m, 16, 32, 1.0f);
    ph_mesh pm = tm_view(&m);
    ph_scene *scene = NULL;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_scene_create(NULL, &scene, &err), PH_OK);
    CHECK_EQ_INT(ph_scene_add_mesh(scene, &pm, NULL, &err), PH_OK);
    CHECK_EQ_INT(ph_scene_commit(scene, &err), PH_OK);
    const ph_aabb box = { { -1, -1, -1 }, { 1, 1, 1 } };
    enum { N = 5000 };
    static ph_ray a[N], b[N], c[N];
    for (int kind = 0; kind < 3; kind++) {
        CHECK_EQ_INT(ph_rays_generate((ph_ray_kind)kind, scene, box, N, 42, a, 1, &err), PH_OK);
        CHECK_EQ_INT(ph_rays_generate((ph_ray_kind)kind, scene, box, N, 42, b, 2, &err), PH_OK);
        CHECK_EQ_INT(ph_rays_generate((ph_ray_kind)kind, scene, box, N, 43, c, 1, &err), PH_OK);
        CHECK(!memcmp(a, b, sizeof a));
        CHECK(memcmp(a, c, sizeof a) != 0);
        int unit = 0, hits = 0;
        for (int i = 0; i < N; i++) {
            unit += fabs(ph_vec3_length(a[i].dir) - 1.0) < 1e-6;
            hits += ph_scene_intersect(scene, &a[i], NULL);
        }
        CHECK_EQ_INT(unit, N);
        if (kind == PH_RAYS_RANDOM) {
            /* from outside the box, aimed into it: all rays start outside the sphere */
            int outside = 0;
            for (int i = 0; i < N; i++) outside += ph_vec3_length(a[i].org) > 1.7f;
            CHECK_EQ_INT(outside, N);
            CHECK(hits > N / 2);
        } else if (kind == PH_RAYS_DIFFUSE) {
            /* bounces start on the sphere, leave it outwards, and never hit it again */
            int on = 0;
            for (int i = 0; i < N; i++) on += fabs(ph_vec3_length(a[i].org) - 1.0) < 0.02 && a[i].tmin > 0;
            CHECK_EQ_INT(on, N);
            CHECK(hits < N / 50);
        } else {
            CHECK(hits > N / 10);
        }
    }
    CHECK_EQ_INT(ph_rays_generate(PH_RAYS_DIFFUSE, NULL, box, N, 1, a, 1, &err), PH_ERROR_INVALID_ARGUMENT);
    const ph_aabb empty = { { 1, 1, 1 }, { -1, -1, -1 } };
    CHECK_EQ_INT(ph_rays_generate(PH_RAYS_RANDOM, NULL, empty, N, 1, a, 1, &err), PH_ERROR_INVALID_ARGUMENT);
    /* diffuse rays for a scene the camera does not see fail clearly */
    const ph_aabb far = { { 100, 100, 100 }, { 101, 101, 101 } };
    CHECK_EQ_INT(ph_rays_generate(PH_RAYS_DIFFUSE, scene, far, 100, 1, a, 1, &err), PH_ERROR_DEGENERATE);
    CHECK_STR_CONTAINS(err.message, "too few for diffuse rays");
    ph_scene_destroy(scene);
    tm_free(&m);
}

/* The camera: the centre pixel looks at `look`, corners span the field of view,
 * and bad cameras are errors. */
static void test_camera(void)
{
    ph_camera cam = { { 0, 0, 5 }, { 0, 0, 0 }, { 0, 1, 0 }, 90.0f };
    ph_camera_frame fr;
    ph_error err = { 0 };
    CHECK_EQ_INT(ph_camera_prepare(&cam, 200, 100, &fr, &err), PH_OK);
    ph_ray c = ph_camera_ray(&fr, 200, 100, 100.0f, 50.0f);
    CHECK_NEAR(c.dir.z, -1.0, 1e-6);
    ph_ray top = ph_camera_ray(&fr, 200, 100, 100.0f, 0.0f);
    CHECK_NEAR(top.dir.y / -top.dir.z, 1.0, 1e-5); /* 45 degrees up: vertical fov 90 */
    ph_ray right = ph_camera_ray(&fr, 200, 100, 200.0f, 50.0f);
    CHECK_NEAR(right.dir.x / -right.dir.z, 2.0, 1e-5); /* aspect 2 */
    ph_camera bad = cam;
    bad.look = bad.eye;
    CHECK_EQ_INT(ph_camera_prepare(&bad, 10, 10, &fr, &err), PH_ERROR_INVALID_ARGUMENT);
    bad = cam;
    bad.up = ph_vec3_make(0, 0, 1);
    CHECK_EQ_INT(ph_camera_prepare(&bad, 10, 10, &fr, &err), PH_ERROR_INVALID_ARGUMENT);
    bad = cam;
    bad.fov_deg = 180.0f;
    CHECK_EQ_INT(ph_camera_prepare(&bad, 10, 10, &fr, &err), PH_ERROR_INVALID_ARGUMENT);
    CHECK_EQ_INT(ph_camera_prepare(&cam, 0, 10, &fr, &err), PH_ERROR_INVALID_ARGUMENT);
    /* a framing camera sees the whole box: its corners project inside the image */
    ph_aabb box = { { 10, 20, 30 }, { 14, 21, 38 } };
    ph_camera f = ph_camera_frame_box(box, ph_vec3_make(0, 0, 0), 40.0f, 1.5f);
    CHECK_EQ_INT(ph_camera_prepare(&f, 300, 200, &fr, &err), PH_OK);
    int inside = 0;
    for (int k = 0; k < 8; k++) {
        ph_vec3 p = ph_vec3_make(k & 1 ? box.hi.x : box.lo.x, k & 2 ? box.hi.y : box.lo.y, k & 4 ? box.hi.z : box.lo.z);
        ph_vec3 d = ph_vec3_sub(p, fr.eye);
        float z = ph_vec3_dot(d, fr.forward);
        float sx = ph_vec3_dot(d, fr.right) / (z * ph_vec3_dot(fr.right, fr.right));
        float sy = ph_vec3_dot(d, fr.down) / (z * ph_vec3_dot(fr.down, fr.down));
        inside += z > 0 && fabsf(sx) <= 1 && fabsf(sy) <= 1;
    }
    CHECK_EQ_INT(inside, 8);
}

int main(void)
{
    RUN(test_raygen);
    RUN(test_camera);
    RUN(test_report_closed_cube);
    RUN(test_report_defects);
    RUN(test_subdivide);
    return test_report();
}
