/*
 * test_fft.c - gr_fft_1d and gr_fft_2d against a direct DFT evaluated here
 * in double (libm), for every power of two 1..1024 and the 2-D sizes
 * 64 x 64 and 256 x 256; inverse(forward(x)) = n x; the plan's errors.
 *
 * Error bound: for unit-variance random input the relative RMS error
 * ||X - X_ref|| / ||X_ref|| of a float radix-2 FFT grows like
 * eps * sqrt(log2 n) on average (and at worst like eps log2 n); the test
 * asserts the worst-case form 1.2e-7 * (log2 n + 1) (eps = 6e-8), which
 * also holds per element to 1e-6 of the RMS. The round trip: 2 x that.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "grotto/water.h"
#include "gr_test.h"

#define PI 3.14159265358979323846

static void *plan_mem;

static gr_fft_plan make_plan(int n)
{
    gr_fft_plan p;
    gr_error err;
    size_t sz = gr_fft_plan_size(n);
    assert_true(sz > 0);
    free(plan_mem);
    plan_mem = malloc(sz);
    assert_non_null(plan_mem);
    if (gr_fft_plan_init(&p, n, plan_mem, sz, &err) != GR_OK) {
        fail_msg("%s", err.msg);
    }
    return p;
}

/* X_k = sum_j x_j exp(sign 2 pi i j k / n), in double; stride s. */
static void dft(const double *xr, const double *xi, double *yr, double *yi, int n, size_t s,
                int sign)
{
    int k, j;
    for (k = 0; k < n; k++) {
        double ar = 0.0, ai = 0.0;
        for (j = 0; j < n; j++) {
            /* j k mod n keeps the angle small and exact */
            double a = (double)sign * 2.0 * PI * (double)(((long)j * k) % n) / (double)n;
            double c = cos(a), si = sin(a);
            ar += xr[j * s] * c - xi[j * s] * si;
            ai += xr[j * s] * si + xi[j * s] * c;
        }
        yr[k * s] = ar;
        yi[k * s] = ai;
    }
}

static double log2i(int n)
{
    int l = 0;
    while ((1 << l) < n) {
        l++;
    }
    return (double)l;
}

/* relative RMS error of (gr, gi) against (wr, wi) */
static double rel_rms(const float *gr_, const float *gi, const double *wr, const double *wi,
                      size_t n)
{
    double e = 0.0, r = 0.0;
    size_t i;
    for (i = 0; i < n; i++) {
        double dr = (double)gr_[i] - wr[i], di = (double)gi[i] - wi[i];
        e += dr * dr + di * di;
        r += wr[i] * wr[i] + wi[i] * wi[i];
    }
    return (r > 0.0) ? sqrt(e / r) : sqrt(e);
}

static void test_1d_vs_dft(void **state)
{
    int n;
    (void)state;
    gr_test_seed(11);
    for (n = 1; n <= 1024; n *= 2) {
        int dir;
        for (dir = 0; dir < 2; dir++) {
            gr_fft_plan p = make_plan(n);
            float *re = malloc(sizeof(float) * (size_t)n), *im = malloc(sizeof(float) * (size_t)n);
            size_t db = sizeof(double) * (size_t)n;
            double *xr = malloc(db), *xi = malloc(db), *yr = malloc(db), *yi = malloc(db);
            double tol = 1.2e-7 * (log2i(n) + 1.0), e;
            int j;
            for (j = 0; j < n; j++) {
                re[j] = gr_test_rnds();
                im[j] = gr_test_rnds();
                xr[j] = (double)re[j];
                xi[j] = (double)im[j];
            }
            dft(xr, xi, yr, yi, n, 1, dir ? 1 : -1);
            gr_fft_1d(&p, re, im, dir);
            e = rel_rms(re, im, yr, yi, (size_t)n);
            if (!(e <= tol)) {
                fail_msg("n = %d inverse = %d: relative RMS error %g > %g", n, dir, e, tol);
            }
            free(re);
            free(im);
            free(xr);
            free(xi);
            free(yr);
            free(yi);
        }
    }
}

static void test_1d_round_trip(void **state)
{
    int n;
    (void)state;
    gr_test_seed(12);
    for (n = 1; n <= 65536; n *= 4) {
        gr_fft_plan p = make_plan(n);
        float *re = malloc(sizeof(float) * (size_t)n), *im = malloc(sizeof(float) * (size_t)n);
        double *xr = malloc(sizeof(double) * (size_t)n), *xi = malloc(sizeof(double) * (size_t)n);
        double tol = 2.4e-7 * (log2i(n) + 1.0), e;
        int j;
        for (j = 0; j < n; j++) {
            re[j] = gr_test_rnds();
            im[j] = gr_test_rnds();
            xr[j] = (double)re[j] * n;
            xi[j] = (double)im[j] * n;
        }
        gr_fft_1d(&p, re, im, 0);
        gr_fft_1d(&p, re, im, 1);
        e = rel_rms(re, im, xr, xi, (size_t)n);
        if (!(e <= tol)) {
            fail_msg("n = %d: inverse(forward(x)) - n x: relative RMS %g > %g", n, e, tol);
        }
        free(re);
        free(im);
        free(xr);
        free(xi);
    }
}

/* The 2-D DFT as row DFTs then column DFTs, in double. */
static void dft2(const double *xr, const double *xi, double *yr, double *yi, int n, int sign)
{
    size_t nn = (size_t)n * (size_t)n;
    double *tr = malloc(sizeof(double) * nn), *ti = malloc(sizeof(double) * nn);
    int r, c;
    for (r = 0; r < n; r++) {
        dft(xr + (size_t)r * n, xi + (size_t)r * n, tr + (size_t)r * n, ti + (size_t)r * n, n, 1,
            sign);
    }
    for (c = 0; c < n; c++) {
        dft(tr + c, ti + c, yr + c, yi + c, n, (size_t)n, sign);
    }
    free(tr);
    free(ti);
}

static void check_2d(int n, int dir)
{
    size_t nn = (size_t)n * (size_t)n, i;
    gr_fft_plan p = make_plan(n);
    float *re = malloc(sizeof(float) * nn), *im = malloc(sizeof(float) * nn);
    double *xr = malloc(sizeof(double) * nn), *xi = malloc(sizeof(double) * nn);
    double *yr = malloc(sizeof(double) * nn), *yi = malloc(sizeof(double) * nn);
    double tol = 1.2e-7 * (2.0 * log2i(n) + 1.0), e;
    for (i = 0; i < nn; i++) {
        re[i] = gr_test_rnds();
        im[i] = gr_test_rnds();
        xr[i] = (double)re[i];
        xi[i] = (double)im[i];
    }
    dft2(xr, xi, yr, yi, n, dir ? 1 : -1);
    gr_fft_2d(&p, re, im, dir);
    e = rel_rms(re, im, yr, yi, nn);
    if (!(e <= tol)) {
        fail_msg("2-D %d x %d inverse = %d: relative RMS error %g > %g", n, n, dir, e, tol);
    }
    /* and back: inverse of the forward is n^2 x */
    gr_fft_2d(&p, re, im, !dir);
    for (i = 0; i < nn; i++) {
        yr[i] = xr[i] * (double)nn;
        yi[i] = xi[i] * (double)nn;
    }
    e = rel_rms(re, im, yr, yi, nn);
    if (!(e <= 2.0 * tol)) {
        fail_msg("2-D %d x %d round trip: relative RMS error %g > %g", n, n, e, 2.0 * tol);
    }
    free(re);
    free(im);
    free(xr);
    free(xi);
    free(yr);
    free(yi);
}

static void test_2d(void **state)
{
    (void)state;
    gr_test_seed(13);
    check_2d(1, 0);
    check_2d(2, 1);
    check_2d(8, 0);
    check_2d(16, 1);
    check_2d(64, 0);
    check_2d(64, 1);
    check_2d(256, 1);
    check_2d(256, 0);
}

/* Same input, same bits, forward and inverse; a delta transforms to ones
 * exactly. */
static void test_deterministic(void **state)
{
    int n = 256;
    size_t nn = (size_t)n * n, i;
    gr_fft_plan p = make_plan(n);
    float *a = malloc(sizeof(float) * nn * 4);
    (void)state;
    gr_test_seed(14);
    for (i = 0; i < nn; i++) {
        a[i] = a[2 * nn + i] = gr_test_rnds();
        a[nn + i] = a[3 * nn + i] = gr_test_rnds();
    }
    gr_fft_2d(&p, a, a + nn, 1);
    gr_fft_2d(&p, a + 2 * nn, a + 3 * nn, 1);
    assert_memory_equal(a, a + 2 * nn, 2 * nn * sizeof(float));
    gr_fft_2d(&p, a, a + nn, 0);
    gr_fft_2d(&p, a + 2 * nn, a + 3 * nn, 0);
    assert_memory_equal(a, a + 2 * nn, 2 * nn * sizeof(float));
    /* a delta at the origin transforms to all ones, exactly */
    memset(a, 0, sizeof(float) * 2 * nn);
    a[0] = 1.0f;
    gr_fft_2d(&p, a, a + nn, 0);
    for (i = 0; i < nn; i++) {
        assert_true(a[i] == 1.0f && a[nn + i] == 0.0f);
    }
    free(a);
}

static void test_plan(void **state)
{
    gr_fft_plan p;
    gr_error err;
    float mem[64];
    (void)state;
    assert_int_equal(gr_fft_plan_size(0), 0);
    assert_int_equal(gr_fft_plan_size(3), 0);
    assert_int_equal(gr_fft_plan_size(131072), 0);
    assert_true(gr_fft_plan_size(65536) > 0);
    assert_int_equal(gr_fft_plan_init(&p, 12, mem, sizeof mem, &err), GR_EINVAL);
    assert_int_equal(gr_fft_plan_init(&p, 64, mem, sizeof mem, &err), GR_ERANGE);
    assert_int_equal(gr_fft_plan_init(NULL, 8, mem, sizeof mem, &err), GR_EINVAL);
    assert_int_equal(gr_fft_plan_init(&p, 8, mem, sizeof mem, &err), GR_OK);
    /* the twiddles: exp(-2 pi i j / 8), rounded once */
    assert_true(p.tw_re[0] == 1.0f && p.tw_im[0] == 0.0f);
    assert_true(p.tw_re[1] == 0.70710677f && p.tw_im[1] == -0.70710677f);
    assert_true(p.tw_re[2] == 0.0f && p.tw_im[2] == -1.0f);
    assert_true(p.rev[1] == 4u && p.rev[3] == 6u && p.rev[6] == 3u);
}

static int teardown(void **state)
{
    (void)state;
    free(plan_mem);
    plan_mem = NULL;
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plan),
        cmocka_unit_test(test_1d_vs_dft),
        cmocka_unit_test(test_1d_round_trip),
        cmocka_unit_test(test_2d),
        cmocka_unit_test(test_deterministic),
    };
    return cmocka_run_group_tests(tests, NULL, teardown);
}
