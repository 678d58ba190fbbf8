/*
 * test_tonemap.c - gr_tonemap_srgb8, gr_exposure_scale, gr_image_to_srgb8:
 * known values of the sRGB curve (IEC 61966-2-1), the knee at 0.0031308,
 * clamping and special values, monotonicity over a fine sweep, and exact
 * powers of two for integer exposure stops; the tone curves (clamp is the
 * old tone map to the bit; filmic is the identity up to the knee, then a
 * shoulder: continuous, slope 1 at the knee, rising, white at the white
 * point, and the documented formula within float rounding).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "grotto/image.h"

/* The reference in double with libm: floor(255 srgb(x) + 0.5). */
static int ref8(double x)
{
    double y = 0.0;
    if (!(x > 0.0)) {
        return 0;
    }
    if (x >= 1.0) {
        return 255;
    }
    y = (x <= 0.0031308) ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
    return (int)floor(y * 255.0 + 0.5);
}

static void test_known_values(void **state)
{
    (void)state;
    assert_int_equal(gr_tonemap_srgb8(0.0f, 1.0f), 0);
    assert_int_equal(gr_tonemap_srgb8(1.0f, 1.0f), 255);
    assert_int_equal(gr_tonemap_srgb8(0.5f, 1.0f), 188);
    assert_int_equal(gr_tonemap_srgb8(0.25f, 2.0f), 188);
    assert_int_equal(gr_tonemap_srgb8(0.18f, 1.0f), 118); /* middle grey */
    assert_int_equal(gr_tonemap_srgb8(2.0f, 1.0f), 255);
    assert_int_equal(gr_tonemap_srgb8(-1.0f, 1.0f), 0);
    assert_int_equal(gr_tonemap_srgb8(-0.0f, 1.0f), 0);
    assert_int_equal(gr_tonemap_srgb8(NAN, 1.0f), 0);
    assert_int_equal(gr_tonemap_srgb8(INFINITY, 1.0f), 255);
    assert_int_equal(gr_tonemap_srgb8(-INFINITY, 1.0f), 0);
    assert_int_equal(gr_tonemap_srgb8(1.0f, NAN), 0);
    assert_int_equal(gr_tonemap_srgb8(1e-30f, 1.0f), 0);
    /* On the linear segment: 12.92 * (1/255) * 255 = 12.92 -> 13. */
    assert_int_equal(gr_tonemap_srgb8(1.0f / 255.0f, 1.0f), 13);
}

static void test_knee(void **state)
{
    float k = 0.0031308f;
    (void)state;
    /* At the knee both pieces give 0.04045 -> 10.31 -> 10. */
    assert_int_equal(gr_tonemap_srgb8(k, 1.0f), 10);
    assert_int_equal(gr_tonemap_srgb8(nextafterf(k, 1.0f), 1.0f), 10);
    assert_int_equal(gr_tonemap_srgb8(nextafterf(k, 0.0f), 1.0f), 10);
    /* The linear piece: 0.5 / (12.92 * 255) is the first value mapping to 1. */
    assert_int_equal(gr_tonemap_srgb8(0.000151f, 1.0f), 0);
    assert_int_equal(gr_tonemap_srgb8(0.000152f, 1.0f), 1);
}

static void test_against_reference(void **state)
{
    int i = 0, off = 0;
    (void)state;
    /* Agreement with the double-precision formula, except within a hair
     * of a rounding boundary (float vs double). */
    for (i = 0; i <= 100000; i++) {
        float x = (float)i / 100000.0f;
        int got = gr_tonemap_srgb8(x, 1.0f), want = ref8((double)x);
        if (got != want) {
            assert_true(got - want == 1 || want - got == 1);
            off++;
        }
    }
    assert_true(off < 20);
}

static void test_monotonic(void **state)
{
    int i = 0, prev = 0;
    (void)state;
    for (i = 0; i <= 1 << 20; i++) {
        float x = (float)i / (float)(1 << 20);
        int v = gr_tonemap_srgb8(x, 1.0f);
        assert_true(v >= prev);
        prev = v;
    }
    assert_int_equal(prev, 255);
    /* Every 8-bit value is reached. */
    {
        int seen[256];
        memset(seen, 0, sizeof seen);
        for (i = 0; i <= 1 << 20; i++) {
            seen[gr_tonemap_srgb8((float)i / (float)(1 << 20), 1.0f)] = 1;
        }
        for (i = 0; i < 256; i++) {
            assert_int_equal(seen[i], 1);
        }
    }
}

static void test_exposure_scale(void **state)
{
    int n = 0;
    (void)state;
    for (n = -149; n <= 127; n++) {
        assert_true(gr_exposure_scale((float)n) == ldexpf(1.0f, n));
    }
    assert_true(gr_exposure_scale(0.0f) == 1.0f);
    assert_true(gr_exposure_scale(-0.0f) == 1.0f);
    assert_true(gr_exposure_scale(128.0f) == INFINITY);
    assert_true(gr_exposure_scale(1e9f) == INFINITY);
    assert_true(gr_exposure_scale(-150.0f) == 0.0f);
    assert_true(gr_exposure_scale(-1e9f) == 0.0f);
    assert_true(isnan(gr_exposure_scale(NAN)));
    /* Non-integer stops: close to 2^x, and between the neighbouring
     * integer stops. */
    assert_true(fabs((double)gr_exposure_scale(0.5f) - sqrt(2.0)) < 1e-6);
    assert_true(fabs((double)gr_exposure_scale(-2.5f) - pow(2.0, -2.5)) < 1e-7);
    assert_true(fabs((double)gr_exposure_scale(10.25f) / pow(2.0, 10.25) - 1.0) < 1e-6);
    {
        float s = -8.0f;
        float prev = gr_exposure_scale(s);
        for (s = -8.0f + 0.125f; s <= 8.0f; s += 0.125f) {
            float v = gr_exposure_scale(s);
            assert_true(v > prev);
            prev = v;
        }
    }
}

static void test_image(void **state)
{
    float px[2 * 2 * 3] = {0.0f, 0.5f, 1.0f, 0.25f, 2.0f, NAN, -1.0f, 0.125f, 0.0625f, 1e9f, 0.0f, 0.5f};
    uint8_t out[12];
    gr_image img;
    int i = 0;
    (void)state;
    img.width = 2;
    img.height = 2;
    img.rgb = px;
    gr_image_to_srgb8(&img, 1.0f, out);
    for (i = 0; i < 12; i++) {
        assert_int_equal(out[i], gr_tonemap_srgb8(px[i], 2.0f));
    }
    assert_int_equal(out[0], 0);
    assert_int_equal(out[1], 255);
    assert_int_equal(out[3], 188);
    assert_int_equal(out[5], 0);
    /* Bad images are ignored rather than crashing. */
    memset(out, 7, sizeof out);
    img.width = 0;
    gr_image_to_srgb8(&img, 0.0f, out);
    gr_image_to_srgb8(NULL, 0.0f, out);
    assert_int_equal(out[0], 7);
}

/* The documented filmic curve in double. */
static double filmic_ref(double x)
{
    const double k = 0.5, w = 16.0, c = (w - k) / (1.0 - k);
    double t = 0.0;
    if (!(x > 0.0)) {
        return 0.0;
    }
    if (x <= k) {
        return x;
    }
    if (x >= w) {
        return 1.0;
    }
    t = (x - k) / (1.0 - k);
    return k + (1.0 - k) * (t * (1.0 + t / (c * c)) / (1.0 + t));
}

static void test_tone_clamp(void **state)
{
    float x = 0.0f;
    int i = 0;
    (void)state;
    assert_true(GR_TONE_CLAMP == 0);
    /* gr_tonemap_srgb8 is the clamp curve, to the bit, everywhere. */
    for (i = 0; i <= 1 << 16; i++) {
        float v = (float)i / (float)(1 << 14); /* [0, 4] */
        assert_int_equal(gr_tonemap_srgb8_tone(v, 1.0f, GR_TONE_CLAMP), gr_tonemap_srgb8(v, 1.0f));
        assert_int_equal(gr_tonemap_srgb8_tone(v, 0.37f, GR_TONE_CLAMP),
                         gr_tonemap_srgb8(v, 0.37f));
    }
    for (x = 1e-30f; x < 1e30f; x *= 3.7f) {
        assert_int_equal(gr_tonemap_srgb8_tone(x, 1.0f, GR_TONE_CLAMP), gr_tonemap_srgb8(x, 1.0f));
        assert_true(gr_tone_curve(x, GR_TONE_CLAMP) == ((x < 1.0f) ? x : 1.0f));
    }
    assert_true(gr_tone_curve(NAN, GR_TONE_CLAMP) == 0.0f);
    assert_true(gr_tone_curve(-1.0f, GR_TONE_CLAMP) == 0.0f);
    assert_true(gr_tone_curve(INFINITY, GR_TONE_CLAMP) == 1.0f);
}

static void test_tone_filmic(void **state)
{
    float prev = 0.0f;
    int i = 0;
    (void)state;
    /* Up to the knee filmic is clamp, to the bit (codes 0 to 188). */
    for (i = 0; i <= 1 << 16; i++) {
        float v = (float)i / (float)(1 << 17); /* [0, 0.5] */
        assert_true(gr_tone_curve(v, GR_TONE_FILMIC) == v);
        assert_int_equal(gr_tonemap_srgb8_tone(v, 1.0f, GR_TONE_FILMIC), gr_tonemap_srgb8(v, 1.0f));
    }
    assert_int_equal(gr_tonemap_srgb8_tone(0.5f, 1.0f, GR_TONE_FILMIC), 188);
    /* Special values. */
    assert_true(gr_tone_curve(NAN, GR_TONE_FILMIC) == 0.0f);
    assert_true(gr_tone_curve(-3.0f, GR_TONE_FILMIC) == 0.0f);
    assert_true(gr_tone_curve(INFINITY, GR_TONE_FILMIC) == 1.0f);
    assert_true(gr_tone_curve(GR_FILMIC_WHITE, GR_TONE_FILMIC) == 1.0f);
    assert_true(gr_tone_curve(1e30f, GR_TONE_FILMIC) == 1.0f);
    assert_int_equal(gr_tonemap_srgb8_tone(INFINITY, 1.0f, GR_TONE_FILMIC), 255);
    assert_int_equal(gr_tonemap_srgb8_tone(NAN, 1.0f, GR_TONE_FILMIC), 0);
    /* Above the knee: the formula (float rounding: a few ulps of 1), below
     * 1 up to the white point, never decreasing, and the highlights that
     * clamp makes white are kept apart: 1, 2, 4 and 8 are 225, 241, 248, 252. */
    for (i = 0; i <= 1 << 16; i++) {
        float x = 0.5f + (15.5f * (float)i / (float)(1 << 16)); /* [0.5, 16] */
        float y = gr_tone_curve(x, GR_TONE_FILMIC);
        if (!(fabs((double)y - filmic_ref((double)x)) <= 4e-7)) {
            fail_msg("filmic(%.9g) = %.9g, want %.9g", (double)x, (double)y, filmic_ref((double)x));
        }
        assert_true(y >= prev);
        assert_true(x >= GR_FILMIC_WHITE || y < 1.0f);
        prev = y;
    }
    assert_int_equal(gr_tonemap_srgb8_tone(1.0f, 1.0f, GR_TONE_FILMIC), 225);
    assert_int_equal(gr_tonemap_srgb8_tone(2.0f, 1.0f, GR_TONE_FILMIC), 241);
    assert_int_equal(gr_tonemap_srgb8_tone(4.0f, 1.0f, GR_TONE_FILMIC), 248);
    assert_int_equal(gr_tonemap_srgb8_tone(8.0f, 1.0f, GR_TONE_FILMIC), 252);
    /* No kink at the knee: the slope just above it is 1 (the second
     * derivative there is -2 (1 - 1/c^2) / (1 - k), about -4, so the chord
     * over h has the slope 1 - 2h, within 3h of 1). */
    {
        double h = 1.0 / 1024.0;
        double slope = (filmic_ref(0.5 + h) - 0.5) / h;
        float y = gr_tone_curve(0.5f + (float)h, GR_TONE_FILMIC);
        assert_true(fabs(slope - 1.0) < 3.0 * h);
        assert_true(fabs(((double)y - 0.5) / h - 1.0) < 3.0 * h);
    }
}

static void test_image_tone(void **state)
{
    float px[2 * 2 * 3] = {0.0f, 0.5f, 1.0f, 0.25f, 2.0f, NAN, -1.0f, 0.125f, 0.0625f, 1e9f, 0.0f, 3.0f};
    uint8_t out[12];
    gr_image img;
    int i = 0;
    (void)state;
    img.width = 2;
    img.height = 2;
    img.rgb = px;
    gr_image_to_srgb8_tone(&img, 1.0f, GR_TONE_FILMIC, out);
    for (i = 0; i < 12; i++) {
        assert_int_equal(out[i], gr_tonemap_srgb8_tone(px[i], 2.0f, GR_TONE_FILMIC));
    }
    assert_int_equal(out[1], 225); /* 0.5 at +1 stop is 1: not white */
    assert_int_equal(out[9], 255);
    gr_image_to_srgb8_tone(&img, 1.0f, GR_TONE_CLAMP, out);
    for (i = 0; i < 12; i++) {
        assert_int_equal(out[i], gr_tonemap_srgb8(px[i], 2.0f));
    }
    memset(out, 7, sizeof out);
    gr_image_to_srgb8_tone(NULL, 0.0f, GR_TONE_FILMIC, out);
    assert_int_equal(out[0], 7);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_known_values),
        cmocka_unit_test(test_knee),
        cmocka_unit_test(test_against_reference),
        cmocka_unit_test(test_monotonic),
        cmocka_unit_test(test_exposure_scale),
        cmocka_unit_test(test_image),
        cmocka_unit_test(test_tone_clamp),
        cmocka_unit_test(test_tone_filmic),
        cmocka_unit_test(test_image_tone),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
