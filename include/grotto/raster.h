/*
 * grotto/raster.h - the pinhole camera (shared by ray casting and, in a
 * later issue, the scanline rasterizer).
 *
 * Pixel (i, j), i the column from the left and j the row from the top, has
 * its centre at (i + 0.5, j + 0.5); a camera ray passes through that centre.
 */
#ifndef GROTTO_RASTER_H
#define GROTTO_RASTER_H

#include "grotto/core.h"
#include "grotto/geom.h"
#include "grotto/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct gr_camera {
    gr_vec3 pos;          /* m */
    gr_vec3 fwd, right, up; /* orthonormal, right-handed: right = fwd x up */
    gr_real tan_half_h;   /* tan(vfov / 2) */
    gr_real aspect;       /* width / height */
    int width, height;    /* pixels */
} gr_camera;

/* Sets up *cam. GR_OK, or GR_EINVAL when look_at == position, up is
 * parallel to the view direction, vfov is outside (0, 179] or a size < 1. */
GR_API gr_status gr_camera_init(gr_camera *cam, const gr_camera_desc *desc, int width, int height,
                                gr_error *err);

/* The ray through image point (px, py) in pixels (the centre of pixel
 * (i, j) is (i + 0.5, j + 0.5)): origin at the camera, unit direction,
 * [0, +inf). */
GR_API gr_ray gr_camera_ray(const gr_camera *cam, gr_real px, gr_real py);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_RASTER_H */
