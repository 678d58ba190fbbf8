/*
 * exposure.c - the automatic exposure (image.exposure = auto): the
 * log-average luminance of the frame shown as middle grey.
 *
 * The idea is the "key" of photographic tone reproduction (Reinhard, Stark,
 * Shirley and Ferwerda, "Photographic Tone Reproduction for Digital
 * Images", SIGGRAPH 2002): a scene's log-average luminance, mapped to the
 * key value 0.18, gives a normal exposure whatever the scene's absolute
 * level. Here, with Y the Rec. 709 luminance of a pixel (0.2126 R +
 * 0.7152 G + 0.0722 B, channels below 0 taken as 0):
 *
 *   pixels that count: every channel finite and Y > 0 (black pixels and
 *       pixels holding NaN or an infinity are left out: no delta is added
 *       under the logarithm, so the result does not depend on the scene's
 *       radiometric unit, and an image scaled by 2^k gets k stops less);
 *   Lavg  = exp((1/n) sum ln Y), the sum in double in pixel order;
 *   stops = log2(0.18 / Lavg) = log2(0.18) - (1/n) sum ln Y / ln 2,
 *       clamped to [-64, 64]; 0 when no pixel counts.
 *
 * The sum runs over the pixels in memory order on one thread, in double,
 * with grotto's own gr_log (src/core/math.c), so the result is a pure
 * function of the image's bits: the same for any thread count, compiler and
 * architecture. The image's rows may come a band at a time, top to bottom
 * (gr_exposure_add): the one running sum in the same order, so the same
 * bits without the whole image. Compiled freestanding.
 */
#include "grotto/image.h"

#define STOPS_MAX 64.0
#define LOG2_KEY (-2.473931188332412)  /* log2(0.18) */
#define INV_LN2 1.4426950408889634     /* 1 / ln 2 */

void gr_exposure_add(gr_exposure_sum *acc, const gr_image *rows)
{
    double sum = 0.0;
    size_t n = 0, count = 0, i = 0;
    if (acc == NULL || rows == NULL || rows->rgb == NULL || rows->width < 1 || rows->height < 1) {
        return;
    }
    sum = acc->sum;
    count = acc->count;
    /* The caller allocated 3 w h floats, so the product fits in size_t. */
    n = (size_t)rows->width * (size_t)rows->height;
    for (i = 0; i < n; i++) {
        const float *p = &rows->rgb[3 * i];
        double r = (double)p[0], g = (double)p[1], b = (double)p[2], y = 0.0;
        if (!gr_isfinite(r) || !gr_isfinite(g) || !gr_isfinite(b)) {
            continue;
        }
        r = (r > 0.0) ? r : 0.0;
        g = (g > 0.0) ? g : 0.0;
        b = (b > 0.0) ? b : 0.0;
        y = ((0.2126 * r) + (0.7152 * g)) + (0.0722 * b);
        if (!(y > 0.0)) {
            continue;
        }
        sum += gr_log(y);
        count++;
    }
    acc->sum = sum;
    acc->count = count;
}

size_t gr_exposure_stops(const gr_exposure_sum *acc, float *stops)
{
    double s = 0.0;
    if (stops != NULL) {
        *stops = 0.0f;
    }
    if (acc == NULL || acc->count == 0) {
        return 0;
    }
    s = LOG2_KEY - ((acc->sum / (double)acc->count) * INV_LN2);
    if (s > STOPS_MAX) {
        s = STOPS_MAX;
    } else if (s < -STOPS_MAX) {
        s = -STOPS_MAX;
    }
    if (stops != NULL) {
        *stops = (float)s;
    }
    return acc->count;
}

size_t gr_image_auto_exposure(const gr_image *img, float *stops)
{
    gr_exposure_sum acc;
    acc.sum = 0.0;
    acc.count = 0;
    gr_exposure_add(&acc, img);
    return gr_exposure_stops(&acc, stops);
}
