/*
 * test_exposure.c - gr_image_auto_exposure (image.exposure = auto): known
 * values (grey images, two-pixel log-averages, the Rec. 709 weights),
 * pixels left out (black, NaN, infinities) and channels below zero taken
 * as 0, the guards (no pixel counts, no image), the [-64, 64] clamp, the
 * shift of an image scaled by 2^k, and a double-precision libm oracle of
 * the documented rule on a random image.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grotto/image.h"

/* |got - want| <= tol, with a message. */
static void near(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) {
        fail_msg("got %.12g, want %.12g (tolerance %g)", got, want, tol);
    }
}

/* The float result is want rounded to a float: within one float ulp of
 * want (the half ulp of the rounding, and the double sum's own error,
 * some 1e-15, can only just cross a rounding boundary). */
static void near_f(float got, double want)
{
    float w = fabsf((float)want);
    near((double)got, want, (double)(nextafterf(w, INFINITY) - w));
}

static gr_image image(float *px, int w, int h)
{
    gr_image img;
    img.width = w;
    img.height = h;
    img.rgb = px;
    return img;
}

/* A w x h image of one grey value (R = G = B = v, so Y = v). */
static float *grey(int w, int h, float v)
{
    float *px = malloc(sizeof(float) * 3 * (size_t)(w * h));
    int i = 0;
    assert_non_null(px);
    for (i = 0; i < 3 * w * h; i++) {
        px[i] = v;
    }
    return px;
}

/* The rule of docs/scene.md in double with libm. */
static double oracle(const float *px, size_t n, size_t *count)
{
    double sum = 0.0, s = 0.0;
    size_t i = 0;
    *count = 0;
    for (i = 0; i < n; i++) {
        double r = (double)px[3 * i], g = (double)px[3 * i + 1], b = (double)px[3 * i + 2];
        double y = 0.0;
        if (!isfinite(r) || !isfinite(g) || !isfinite(b)) {
            continue;
        }
        y = 0.2126 * fmax(r, 0.0) + 0.7152 * fmax(g, 0.0) + 0.0722 * fmax(b, 0.0);
        if (y > 0.0) {
            sum += log(y);
            (*count)++;
        }
    }
    if (*count == 0) {
        return 0.0;
    }
    s = log2(0.18) - sum / (double)*count / log(2.0);
    return fmin(fmax(s, -64.0), 64.0);
}

/* Middle grey needs no exposure; a grey 2 stops darker needs +2. The float
 * nearest 0.18 is not 0.18, hence the tolerance of the float result. */
static void test_grey(void **state)
{
    static const float v[] = {0.18f, 0.045f, 0.72f, 1.0f, 1e-6f, 5e3f};
    size_t i = 0;
    (void)state;
    for (i = 0; i < sizeof v / sizeof v[0]; i++) {
        float *px = grey(5, 3, v[i]);
        gr_image img = image(px, 5, 3);
        float stops = 99.0f;
        assert_int_equal(gr_image_auto_exposure(&img, &stops), 15);
        near_f(stops, log2(0.18 / (double)v[i]));
        free(px);
    }
}

/* The log-average of two pixels is their geometric mean. */
static void test_two_pixels(void **state)
{
    float px[6] = {0.01f, 0.01f, 0.01f, 0.64f, 0.64f, 0.64f};
    gr_image img = image(px, 2, 1);
    float stops = 0.0f;
    (void)state;
    assert_int_equal(gr_image_auto_exposure(&img, &stops), 2);
    near_f(stops, log2(0.18 / sqrt((double)0.01f * (double)0.64f)));
}

/* Y = 0.2126 R + 0.7152 G + 0.0722 B: a pure primary of luminance 0.18 is
 * middle grey. */
static void test_weights(void **state)
{
    static const double w[3] = {0.2126, 0.7152, 0.0722};
    int c = 0;
    (void)state;
    for (c = 0; c < 3; c++) {
        float px[3] = {0.0f, 0.0f, 0.0f};
        gr_image img = image(px, 1, 1);
        float stops = 99.0f;
        px[c] = (float)(0.18 / w[c]);
        assert_int_equal(gr_image_auto_exposure(&img, &stops), 1);
        near((double)stops, log2(0.18 / (w[c] * (double)px[c])), 1e-7);
    }
}

/* Black, NaN and infinite pixels are left out: the result is the same bits
 * as for the other pixels alone. A channel below zero counts as 0. */
static void test_left_out(void **state)
{
    float good[6] = {0.3f, 0.2f, 0.1f, 0.02f, 0.03f, 0.05f};
    float mixed[3 * 8] = {
        0.3f, 0.2f, 0.1f,                      /* good */
        0.0f, 0.0f, 0.0f,                      /* black */
        NAN, 0.5f, 0.5f,                       /* NaN */
        0.5f, INFINITY, 0.5f,                  /* +inf */
        0.5f, 0.5f, -INFINITY,                 /* -inf */
        -1.0f, -2.0f, 0.0f,                    /* below zero: black */
        0.02f, 0.03f, 0.05f,                   /* good */
        -0.0f, 0.0f, -0.0f,                    /* black */
    };
    float neg[3] = {-5.0f, 0.25f, 0.0f}, pos[3] = {0.0f, 0.25f, 0.0f};
    gr_image a = image(good, 2, 1), b = image(mixed, 4, 2);
    float sa = 0.0f, sb = 1.0f;
    (void)state;
    assert_int_equal(gr_image_auto_exposure(&a, &sa), 2);
    assert_int_equal(gr_image_auto_exposure(&b, &sb), 2);
    assert_memory_equal(&sa, &sb, sizeof sa);
    a = image(neg, 1, 1);
    b = image(pos, 1, 1);
    assert_int_equal(gr_image_auto_exposure(&a, &sa), 1);
    assert_int_equal(gr_image_auto_exposure(&b, &sb), 1);
    assert_memory_equal(&sa, &sb, sizeof sa);
}

/* No pixel counts (all black, all NaN) or no image: 0 stops, 0 returned. */
static void test_guards(void **state)
{
    float black[12] = {0}, nan3[6] = {NAN, NAN, NAN, INFINITY, 1.0f, 1.0f};
    gr_image img = image(black, 2, 2);
    float stops = 5.0f;
    (void)state;
    assert_int_equal(gr_image_auto_exposure(&img, &stops), 0);
    assert_true(stops == 0.0f);
    img = image(nan3, 2, 1);
    stops = 5.0f;
    assert_int_equal(gr_image_auto_exposure(&img, &stops), 0);
    assert_true(stops == 0.0f);
    stops = 5.0f;
    assert_int_equal(gr_image_auto_exposure(NULL, &stops), 0);
    assert_true(stops == 0.0f);
    img = image(black, 0, 2);
    stops = 5.0f;
    assert_int_equal(gr_image_auto_exposure(&img, &stops), 0);
    assert_true(stops == 0.0f);
    img = image(NULL, 2, 2);
    assert_int_equal(gr_image_auto_exposure(&img, &stops), 0);
    /* stops may be NULL: the count alone. */
    img = image(nan3, 2, 1);
    nan3[0] = nan3[1] = nan3[2] = 0.5f;
    assert_int_equal(gr_image_auto_exposure(&img, NULL), 1);
}

/* Far too dark or too bright: the documented range of image.exposure. */
static void test_clamp(void **state)
{
    float dark[3] = {1e-30f, 1e-30f, 1e-30f}, sub[3] = {1e-45f, 0.0f, 0.0f};
    float bright[3] = {3e38f, 3e38f, 3e38f};
    gr_image img = image(dark, 1, 1);
    float stops = 0.0f;
    (void)state;
    assert_int_equal(gr_image_auto_exposure(&img, &stops), 1);
    assert_true(stops == 64.0f);
    img = image(sub, 1, 1); /* a subnormal red: still a pixel that counts */
    assert_int_equal(gr_image_auto_exposure(&img, &stops), 1);
    assert_true(stops == 64.0f);
    img = image(bright, 1, 1);
    assert_int_equal(gr_image_auto_exposure(&img, &stops), 1);
    assert_true(stops == -64.0f);
}

/* An image scaled by 2^k needs k stops less (up to the rounding of the
 * sum), and the result agrees with the libm oracle of the rule. */
static void test_scale_and_oracle(void **state)
{
    enum { W = 37, H = 23 };
    float px[3 * W * H], scaled[3 * W * H];
    uint64_t h = 777;
    size_t i = 0, count = 0;
    int k = 0;
    float s0 = 0.0f;
    gr_image img = image(px, W, H);
    (void)state;
    for (i = 0; i < 3 * (size_t)(W * H); i++) {
        double u = 0.0;
        h = h * 6364136223846793005ULL + 1442695040888963407ULL;
        u = (double)(h >> 11) / 9007199254740992.0;
        /* 12 decades of radiance, a few zeros and negatives */
        px[i] = (i % 29 == 0) ? 0.0f : (i % 31 == 0) ? -0.5f : (float)pow(10.0, 12.0 * u - 8.0);
    }
    px[3 * 5] = NAN;
    assert_int_equal(gr_image_auto_exposure(&img, &s0), (size_t)(W * H - 1));
    near_f(s0, oracle(px, (size_t)(W * H), &count));
    assert_int_equal(count, (size_t)(W * H - 1));
    for (k = -20; k <= 20; k += 5) {
        float sk = 0.0f;
        gr_image si = image(scaled, W, H);
        for (i = 0; i < 3 * (size_t)(W * H); i++) {
            scaled[i] = ldexpf(px[i], k);
        }
        assert_int_equal(gr_image_auto_exposure(&si, &sk), (size_t)(W * H - 1));
        /* s0 and sk each rounded to a float: 2 ulps of the larger. */
        near((double)sk, (double)s0 - k, 2.0 * (double)(nextafterf(24.0f, INFINITY) - 24.0f));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_grey),
        cmocka_unit_test(test_two_pixels),
        cmocka_unit_test(test_weights),
        cmocka_unit_test(test_left_out),
        cmocka_unit_test(test_guards),
        cmocka_unit_test(test_clamp),
        cmocka_unit_test(test_scale_and_oracle),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
