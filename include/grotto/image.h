/*
 * grotto/image.h - the linear radiance image and tone mapping to 8 bits.
 *
 * Memory: a gr_image points at caller-owned floats. Pure computation; the
 * file writers are in grotto/io.h.
 */
#ifndef GROTTO_IMAGE_H
#define GROTTO_IMAGE_H

#include "grotto/core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Linear RGB radiance, 3 floats a pixel, rows top to bottom, no padding. */
typedef struct gr_image {
    int width, height; /* pixels, >= 1 */
    float *rgb;        /* 3 * width * height floats, owned by the caller */
} gr_image;

/* One channel to 8 bits: v * 2^exposure, clamped to [0, 1], the sRGB
 * transfer curve (IEC 61966-2-1), then floor(x * 255 + 0.5). NaN maps to 0,
 * +inf to 255. Deterministic (grotto's own powf). */
GR_API uint8_t gr_tonemap_srgb8(float v, float exposure_scale);

/* 2^stops, exactly for integer stops (for gr_tonemap_srgb8). */
GR_API float gr_exposure_scale(float stops);

/* Tone maps the whole image into out[0 .. 3 w h) (RGB, 8 bits each). */
GR_API void gr_image_to_srgb8(const gr_image *img, float exposure_stops, uint8_t *out);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_IMAGE_H */
