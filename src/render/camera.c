/*
 * camera.c - the pinhole camera (Shirley & Marschner, "Fundamentals of
 * Computer Graphics", 4.3: orthonormal basis from view and up, image plane at
 * distance 1 scaled by tan(fov/2)).
 */
#include "polyhit/camera.h"
#include "polyhit/geom.h"

#include "core/internal.h"

#include <math.h>

#define PH_PI 3.14159265358979323846

ph_status ph_camera_prepare(const ph_camera *camera, uint32_t width, uint32_t height,
                            ph_camera_frame *frame, ph_error *err)
{
    if (!camera || !frame)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "ph_camera_prepare: NULL argument");
    if (width == 0 || height == 0)
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "image size %ux%u is empty",
                             (unsigned)width, (unsigned)height);
    if (!ph_vec3_is_finite(camera->eye) || !ph_vec3_is_finite(camera->look) ||
        !ph_vec3_is_finite(camera->up) || !(camera->fov_deg > 0.0f && camera->fov_deg < 180.0f))
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT,
                             "camera needs finite eye, look and up and a field of view in (0, 180) degrees");
    const ph_vec3 view = ph_vec3_sub(camera->look, camera->eye);
    if (!(ph_vec3_length(view) > 0.0f))
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "camera eye and look point are the same");
    const ph_vec3 f = ph_vec3_normalize(view);
    const ph_vec3 r = ph_vec3_cross(f, camera->up);
    if (!(ph_vec3_length(r) > 1e-6f * (ph_vec3_length(camera->up) + 1e-30f)))
        return ph__error_set(err, PH_ERROR_INVALID_ARGUMENT, "camera up direction is parallel to the view");
    const ph_vec3 right = ph_vec3_normalize(r);
    const ph_vec3 upv = ph_vec3_cross(right, f);
    const float half_h = (float)tan(camera->fov_deg * PH_PI / 360.0);
    const float half_w = half_h * (float)width / (float)height;
    frame->eye = camera->eye;
    frame->forward = f;
    frame->right = ph_vec3_scale(right, half_w);
    frame->down = ph_vec3_scale(upv, -half_h);
    return PH_OK;
}

ph_ray ph_camera_ray(const ph_camera_frame *frame, uint32_t width, uint32_t height, float px,
                     float py)
{
    const float sx = 2.0f * px / (float)width - 1.0f;
    const float sy = 2.0f * py / (float)height - 1.0f;
    const ph_vec3 d = ph_vec3_add(frame->forward, ph_vec3_add(ph_vec3_scale(frame->right, sx),
                                                                ph_vec3_scale(frame->down, sy)));
    ph_ray ray = { frame->eye, 0.0f, ph_vec3_normalize(d), INFINITY };
    return ray;
}

ph_camera ph_camera_frame_box(ph_aabb box, ph_vec3 view_dir, float fov_deg, float aspect)
{
    ph_camera cam;
    ph_vec3 lo = box.lo, hi = box.hi;
    if (!(ph_vec3_is_finite(lo) && ph_vec3_is_finite(hi)) || lo.x > hi.x || lo.y > hi.y || lo.z > hi.z) {
        lo = ph_vec3_make(-1, -1, -1);
        hi = ph_vec3_make(1, 1, 1);
    }
    const ph_vec3 c = ph_vec3_scale(ph_vec3_add(lo, hi), 0.5f);
    float radius = 0.5f * ph_vec3_length(ph_vec3_sub(hi, lo));
    if (!(radius > 0.0f))
        radius = 1.0f;
    ph_vec3 dir = ph_vec3_length(view_dir) > 0.0f ? ph_vec3_normalize(view_dir)
                                                   : ph_vec3_normalize(ph_vec3_make(-0.45f, -0.35f, -1.0f));
    if (!(fov_deg > 0.0f && fov_deg < 180.0f))
        fov_deg = 40.0f;
    /* The sphere must fit both the vertical and the horizontal field of view. */
    double half = fov_deg * PH_PI / 360.0;
    if (aspect > 0.0f && aspect < 1.0f)
        half = atan(tan(half) * aspect);
    const float dist = radius / (float)sin(half) * 1.05f;
    cam.look = c;
    cam.eye = ph_vec3_sub(c, ph_vec3_scale(dir, dist));
    cam.up = fabsf(dir.y) > 0.99f ? ph_vec3_make(0, 0, -1) : ph_vec3_make(0, 1, 0);
    cam.fov_deg = fov_deg;
    return cam;
}
