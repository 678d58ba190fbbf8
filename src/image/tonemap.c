/*
 * tonemap.c - linear radiance to 8-bit sRGB.
 *
 * Per channel: x = v * 2^exposure, through the tone curve (clamp: x clamped
 * to [0, 1], NaN and negatives to 0, +inf to 1; filmic: a shoulder above
 * GR_FILMIC_KNEE, see gr_tone_curve), the sRGB transfer function of IEC 61966-2-1:1999 section 4.7
 * (12.92 x for x <= 0.0031308, else 1.055 x^(1/2.4) - 0.055), then
 * floor(y * 255 + 0.5). Everything is computed in float with grotto's own
 * gr_powf, so the bytes are the same on every compiler and architecture
 * (the build uses -ffp-contract=off, so no fused multiply-add sneaks in).
 *
 * Freestanding: no C library at all.
 */
#include "grotto/image.h"

/* 2^n as a float, built from its bit pattern: exact for every n in
 * [-149, 127] (normal and subnormal powers of two), 0 below, +inf above. */
static float pow2_int(int n)
{
    union {
        uint32_t u;
        float f;
    } b;
    if (n > 127) {
        b.u = 0x7f800000u;
    } else if (n >= -126) {
        b.u = (uint32_t)(n + 127) << 23;
    } else if (n >= -149) {
        b.u = (uint32_t)1 << (n + 149);
    } else {
        b.u = 0;
    }
    return b.f;
}

float gr_exposure_scale(float stops)
{
    float fl = 0.0f;
    int n = 0;
    if (stops != stops) {
        return stops; /* NaN in, NaN out: the caller validates stops */
    }
    if (stops >= 1024.0f) {
        return pow2_int(1024);
    }
    if (stops <= -1024.0f) {
        return 0.0f;
    }
    /* floor by truncation toward zero and a correction: |stops| < 1024,
     * so the conversion to int is exact and defined. */
    n = (int)stops;
    if ((float)n > stops) {
        n -= 1;
    }
    fl = stops - (float)n; /* exact: both in the same binade range */
    if (fl == 0.0f) {
        return pow2_int(n);
    }
    /* Non-integer stops: 2^n exactly times 2^frac (frac in (0, 1)), so the
     * only rounding is in gr_powf and one multiply. Split 2^n so that a
     * large n does not overflow before the fraction is applied. */
    {
        float f = gr_powf(2.0f, fl);
        int h = n / 2;
        return (f * pow2_int(h)) * pow2_int(n - h);
    }
}

float gr_tone_curve(float x, gr_tone tone)
{
    const float k = GR_FILMIC_KNEE;
    /* c = (w - k) / (1 - k): the white point in units of t. */
    const float c = (GR_FILMIC_WHITE - GR_FILMIC_KNEE) / (1.0f - GR_FILMIC_KNEE);
    float t = 0.0f, g = 0.0f;
    if (!(x > 0.0f)) {
        return 0.0f; /* zero, negative, or NaN */
    }
    if (tone != GR_TONE_FILMIC || x <= k) {
        return (x < 1.0f) ? x : 1.0f;
    }
    if (x >= GR_FILMIC_WHITE) {
        return 1.0f; /* includes +inf */
    }
    /* The shoulder: g(t) = t (1 + t / c^2) / (1 + t), an extended Reinhard
     * curve in t = (x - k) / (1 - k): g(0) = 0, g'(0) = 1 (no kink at the
     * knee), g' > 0, g(c) = 1. t < c, so g < 1 up to rounding. */
    t = (x - k) / (1.0f - k);
    g = (t * (1.0f + (t / (c * c)))) / (1.0f + t);
    x = k + ((1.0f - k) * g);
    return (x < 1.0f) ? x : 1.0f;
}

/* The sRGB encoding and rounding of an already tone-mapped x in [0, 1]. */
static uint8_t encode8(float x)
{
    float y = 0.0f;
    if (!(x > 0.0f)) {
        return 0;
    }
    if (x >= 1.0f) {
        return 255;
    }
    if (x <= 0.0031308f) {
        y = 12.92f * x;
    } else {
        y = (1.055f * gr_powf(x, 1.0f / 2.4f)) - 0.055f;
    }
    y = (y * 255.0f) + 0.5f;
    /* y is in [0.5, 255.5]; a powf a few ulps high near 1 must not wrap. */
    if (y >= 255.0f) {
        return 255;
    }
    return (uint8_t)(int)y; /* truncation = floor, y > 0 */
}

uint8_t gr_tonemap_srgb8_tone(float v, float exposure_scale, gr_tone tone)
{
    return encode8(gr_tone_curve(v * exposure_scale, tone));
}

uint8_t gr_tonemap_srgb8(float v, float exposure_scale)
{
    return gr_tonemap_srgb8_tone(v, exposure_scale, GR_TONE_CLAMP);
}

void gr_image_to_srgb8_tone(const gr_image *img, float exposure_stops, gr_tone tone,
                            uint8_t *out)
{
    float s = 0.0f;
    size_t n = 0, i = 0;
    if (img == NULL || img->rgb == NULL || out == NULL || img->width < 1 || img->height < 1) {
        return;
    }
    /* The caller allocated 3 w h floats, so the product fits in size_t. */
    n = (size_t)img->width * (size_t)img->height * 3u;
    s = gr_exposure_scale(exposure_stops);
    for (i = 0; i < n; i++) {
        out[i] = gr_tonemap_srgb8_tone(img->rgb[i], s, tone);
    }
}

void gr_image_to_srgb8(const gr_image *img, float exposure_stops, uint8_t *out)
{
    gr_image_to_srgb8_tone(img, exposure_stops, GR_TONE_CLAMP, out);
}
