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

/* The tone curve, applied to the exposed linear value x = v * 2^exposure
 * before the sRGB encoding (docs/scene.md, image.tone). */
typedef enum gr_tone {
    GR_TONE_CLAMP = 0, /* x clamped to [0, 1]: every x >= 1 is white */
    GR_TONE_FILMIC     /* x up to the knee GR_FILMIC_KNEE as it is, then a
                          smooth shoulder reaching 1 at GR_FILMIC_WHITE */
} gr_tone;

#define GR_FILMIC_KNEE 0.5f   /* exposed linear value where the shoulder starts */
#define GR_FILMIC_WHITE 16.0f /* exposed linear value shown as white (4 stops over 1) */

/* The tone curve of tone at the exposed linear value x: clamp gives x in
 * [0, 1]; filmic gives x for x <= GR_FILMIC_KNEE (k), then
 * k + (1 - k) t (1 + t / c^2) / (1 + t) with t = (x - k) / (1 - k) and
 * c = (GR_FILMIC_WHITE - k) / (1 - k), which has slope 1 at the knee, rises
 * steadily and is 1 from GR_FILMIC_WHITE on. NaN and x <= 0 give 0, +inf
 * gives 1. Float arithmetic only: the same bits everywhere. */
GR_API float gr_tone_curve(float x, gr_tone tone);

/* One channel to 8 bits: v * 2^exposure, clamped to [0, 1], the sRGB
 * transfer curve (IEC 61966-2-1), then floor(x * 255 + 0.5). NaN maps to 0,
 * +inf to 255. Deterministic (grotto's own powf). */
GR_API uint8_t gr_tonemap_srgb8(float v, float exposure_scale);

/* The same with a tone curve: gr_tone_curve(v * exposure_scale, tone),
 * then the sRGB curve and the rounding of gr_tonemap_srgb8 (which is this
 * with GR_TONE_CLAMP, to the bit). */
GR_API uint8_t gr_tonemap_srgb8_tone(float v, float exposure_scale, gr_tone tone);

/* 2^stops, exactly for integer stops (for gr_tonemap_srgb8). */
GR_API float gr_exposure_scale(float stops);

/* Tone maps the whole image into out[0 .. 3 w h) (RGB, 8 bits each). */
GR_API void gr_image_to_srgb8(const gr_image *img, float exposure_stops, uint8_t *out);

/* The same with a tone curve (gr_image_to_srgb8 is GR_TONE_CLAMP). */
GR_API void gr_image_to_srgb8_tone(const gr_image *img, float exposure_stops, gr_tone tone,
                                   uint8_t *out);

/* Key value of the automatic exposure: the log-average luminance is shown
 * as this linear value (middle grey, as in photographic tone
 * reproduction). */
#define GR_AUTO_EXPOSURE_KEY 0.18

/* The automatic exposure of img in stops (image.exposure = auto,
 * docs/scene.md): with the luminance Y = 0.2126 R + 0.7152 G + 0.0722 B
 * (Rec. 709, each channel below 0 taken as 0) and the pixels that count
 * (every channel finite and Y > 0), the log-average
 * Lavg = exp(mean of ln Y), summed in double in pixel order (rows top to
 * bottom, left to right), and
 *     stops = log2(GR_AUTO_EXPOSURE_KEY / Lavg),
 * clamped to [-64, 64] (the range of a numeric image.exposure). Returns how
 * many pixels counted; with none (an all-black or all-non-finite image, or
 * no image) *stops = 0. A pure function of the image's bits: the same for
 * any thread count, compiler or architecture. stops may be NULL. */
GR_API size_t gr_image_auto_exposure(const gr_image *img, float *stops);

/* The same a band of rows at a time, for a caller that never holds the
 * whole image: acc zeroed ({0}), gr_exposure_add for each band in order
 * from the top (rows: width x height floats, as gr_image), then
 * gr_exposure_stops: the very bits of gr_image_auto_exposure on the whole
 * image (one running sum in the same pixel order). */
typedef struct gr_exposure_sum {
    double sum;   /* of ln Y over the pixels that count */
    size_t count; /* those pixels */
} gr_exposure_sum;
GR_API void gr_exposure_add(gr_exposure_sum *acc, const gr_image *rows);
GR_API size_t gr_exposure_stops(const gr_exposure_sum *acc, float *stops);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_IMAGE_H */
