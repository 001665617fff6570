/*
 * polyhit/camera.h - a pinhole camera, used by the renderer and by
 * `polyhit rays --kind primary`.
 */
#ifndef POLYHIT_CAMERA_H
#define POLYHIT_CAMERA_H

#include "core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A pinhole camera at `eye` looking at `look`, with `up` roughly up and a
 * vertical field of view of fov_deg degrees. */
typedef struct ph_camera {
    ph_vec3 eye;     /* centre of projection */
    ph_vec3 look;    /* a point the camera looks at (the image centre) */
    ph_vec3 up;      /* up direction; need not be perpendicular to the view */
    float   fov_deg; /* vertical field of view in degrees, in (0, 180) */
} ph_camera;

/* The camera basis, precomputed for ray generation. */
typedef struct ph_camera_frame {
    ph_vec3 eye;     /* ray origin */
    ph_vec3 forward; /* unit view direction */
    ph_vec3 right;   /* unit, image +x, scaled by the half-width of the image plane at distance 1 */
    ph_vec3 down;    /* unit, image +y (down), scaled by the half-height */
} ph_camera_frame;

/* Prepares a camera for an image of width x height pixels. Returns
 * PH_ERROR_INVALID_ARGUMENT for a zero image size, eye == look, up parallel to
 * the view, a field of view outside (0, 180) or non-finite values. */
PH_API ph_status ph_camera_prepare(const ph_camera *camera, uint32_t width, uint32_t height,
                                   ph_camera_frame *frame, ph_error *err);

/* The primary ray through image position (px, py), measured in pixels from
 * the top-left corner of the image (pixel (i, j) covers [i, i+1) x [j, j+1)).
 * The direction is unit length, tmin = 0, tmax = +inf. */
PH_API ph_ray ph_camera_ray(const ph_camera_frame *frame, uint32_t width, uint32_t height,
                            float px, float py);

/* A camera that frames an axis-aligned box: looking at its centre along
 * view_dir (zero vector: a three-quarter view from the front, above and to the
 * right), far enough back for the bounding sphere to fit the field of view. */
PH_API ph_camera ph_camera_frame_box(ph_aabb box, ph_vec3 view_dir, float fov_deg,
                                     float aspect);

#ifdef __cplusplus
}
#endif

#endif /* POLYHIT_CAMERA_H */
