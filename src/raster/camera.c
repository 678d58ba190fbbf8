/*
 * camera.c - the pinhole camera: an orthonormal basis from the scene's
 * position / look_at / up, and the primary ray through an image point.
 *
 * Algorithm: the usual look-at pinhole (e.g. Shirley & Marschner,
 * "Fundamentals of Computer Graphics", 3rd ed., sec. 4.3 and 7.1.3):
 *   fwd   = normalize(look_at - position)
 *   right = normalize(fwd x up_world)
 *   up    = right x fwd
 * so (right, up, -fwd) is a right-handed frame: the camera looks down its
 * own -z, as in OpenGL.
 * Image point (px, py) in pixels, row 0 at the top, maps to
 *   dir = normalize(fwd + sx right + sy up),
 *   sx = (2 px / W - 1) * aspect * tan(vfov / 2),
 *   sy = (1 - 2 py / H) * tan(vfov / 2),
 * so the vertical field of view spans the image height and the pixel
 * (i, j) centre (i + 0.5, j + 0.5) is where its ray goes.
 *
 * Invariants: after a GR_OK init, fwd, right and up are unit and mutually
 * orthogonal (to rounding), tan_half_h > 0, aspect > 0. gr_camera_ray
 * always returns a unit direction, tmin = 0 and tmax = +inf.
 *
 * Determinism: +, -, *, /, gr_sqrtf and gr_tanf only; the same bits on
 * every platform. No state; gr_camera_ray is thread-safe.
 */
#include "grotto/raster.h"

/* |fwd x up| below this (both unit) counts as parallel: about 0.006 degrees,
 * well above float rounding of the cross product of unit vectors. */
#define PARALLEL_EPS GR_R(1e-4)

static int finite3(gr_vec3 v)
{
    return gr_isfinitef(v.x) && gr_isfinitef(v.y) && gr_isfinitef(v.z);
}

gr_status gr_camera_init(gr_camera *cam, const gr_camera_desc *desc, int width, int height,
                         gr_error *err)
{
    gr_vec3 fwd, upw, right;
    gr_real l2, half;

    if (cam == NULL || desc == NULL) {
        return gr_error_set(err, GR_EINVAL, "camera: no camera or description given");
    }
    if (width < 1 || height < 1) {
        return gr_error_set(err, GR_EINVAL,
                            "image.width and image.height must be at least 1 (got %d x %d)",
                            width, height);
    }
    if (!finite3(desc->position) || !finite3(desc->look_at) || !finite3(desc->up)) {
        return gr_error_set(err, GR_EINVAL,
                            "camera.position, camera.look_at and camera.up must be finite");
    }
    /* Written as a negated range test so that NaN fails it. */
    if (!(desc->vfov > GR_R(0.0) && desc->vfov <= GR_R(179.0))) {
        return gr_error_set(err, GR_EINVAL, "camera.vfov must be in (0, 179] degrees");
    }
    fwd = gr_v3_sub(desc->look_at, desc->position);
    l2 = gr_v3_dot(fwd, fwd);
    if (!(l2 > GR_R(0.0)) || !gr_isfinitef(l2)) {
        return gr_error_set(err, GR_EINVAL, "camera.look_at must differ from camera.position");
    }
    fwd = gr_v3_normalize(fwd);
    upw = desc->up;
    l2 = gr_v3_dot(upw, upw);
    if (!(l2 > GR_R(0.0)) || !gr_isfinitef(l2)) {
        return gr_error_set(err, GR_EINVAL, "camera.up must not be zero");
    }
    upw = gr_v3_normalize(upw);
    right = gr_v3_cross(fwd, upw);
    if (!(gr_v3_length(right) > PARALLEL_EPS)) {
        return gr_error_set(err, GR_EINVAL,
                            "camera.up is parallel to the view direction (camera.look_at - camera.position)");
    }
    right = gr_v3_normalize(right);

    half = GR_R(0.5) * desc->vfov * (GR_PIF / GR_R(180.0));
    cam->pos = desc->position;
    cam->fwd = fwd;
    cam->right = right;
    /* right and fwd are unit and orthogonal, so up is unit already;
     * normalising once more removes the last ulp of drift. */
    cam->up = gr_v3_normalize(gr_v3_cross(right, fwd));
    cam->tan_half_h = gr_tanf(half);
    cam->aspect = (gr_real)width / (gr_real)height;
    cam->width = width;
    cam->height = height;
    return GR_OK;
}

gr_ray gr_camera_ray(const gr_camera *cam, gr_real px, gr_real py)
{
    gr_ray r;
    gr_real sx, sy;
    gr_vec3 d;

    sx = ((GR_R(2.0) * px / (gr_real)cam->width) - GR_R(1.0)) * cam->aspect * cam->tan_half_h;
    sy = (GR_R(1.0) - (GR_R(2.0) * py / (gr_real)cam->height)) * cam->tan_half_h;
    d = gr_v3_madd(gr_v3_madd(cam->fwd, cam->right, sx), cam->up, sy);
    r.org = cam->pos;
    r.dir = gr_v3_normalize(d);
    r.tmin = GR_R(0.0);
    r.tmax = gr_inff();
    return r;
}
