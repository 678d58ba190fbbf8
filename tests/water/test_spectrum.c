/*
 * test_spectrum.c - the spectral ocean (Tessendorf 2001): its variance
 * against the spectrum it samples, the spectral derivatives against a
 * direct Fourier differentiation in double, periodicity, determinism in
 * the seed and in time, unit normals, and the choppy displacement.
 *
 * Variance, two claims with their tolerances:
 *  1. the discrete sum V_d = sum_k S(k) dk^2 over the patch's modes (the
 *     expected value of the mean of h^2, exactly) approximates the integral
 *     of S (Phillips: alpha L^2 / 4 in closed form; JONSWAP: a quadrature
 *     here) within 3% (measured: 1.2%) for a patch much larger than the
 *     peak wavelength and a grid that resolves the tail;
 *  2. the library's patches, averaged over seeds, have mean h^2 within
 *     5 standard errors of V_d (the standard error from the modes' own
 *     spread, computed here) plus 1% for float rounding.
 * S(k) is coded here again from docs/water.md, independently of the
 * library's.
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
#define G 9.81

static gr_waves_desc base_desc(gr_wave_spectrum sp, float patch, int n)
{
    gr_scene s;
    gr_scene_default(&s);
    s.waves.model = GR_WAVES_SPECTRUM;
    s.waves.spectrum = sp;
    s.waves.patch = patch;
    s.waves.resolution = n;
    s.waves.calm = 1.0f;
    return s.waves;
}

static gr_waves *make(const gr_waves_desc *d, uint32_t seed, void **mem)
{
    gr_error err;
    gr_waves *w = NULL;
    size_t sz = gr_waves_size_bytes(d);
    assert_true(sz > 0);
    *mem = malloc(sz);
    assert_non_null(*mem);
    if (gr_waves_init(d, seed, *mem, sz, &w, &err) != GR_OK) {
        fail_msg("%s", err.msg);
    }
    return w;
}

/* The omnidirectional wavenumber spectrum F(k), m^3 (docs/water.md). */
static double omni(const gr_waves_desc *d, double k)
{
    double u = (double)d->wind_speed;
    if (d->spectrum == GR_SPECTRUM_PHILLIPS) {
        double l = u * u / G;
        return 0.5 * 8.1e-3 * pow(k, -3.0) * exp(-1.0 / (k * l * k * l));
    } else {
        double f = (double)d->fetch, chi = G * f / (u * u);
        double alpha = 0.076 * pow(chi, -0.22), wp = 22.0 * cbrt(G * G / (u * f));
        double w = sqrt(G * k), sig = (w <= wp) ? 0.07 : 0.09;
        double r = exp(-(w - wp) * (w - wp) / (2.0 * sig * sig * wp * wp));
        double sw = alpha * G * G * pow(w, -5.0) * exp(-1.25 * pow(wp / w, 4.0)) * pow(3.3, r);
        return sw * G / (2.0 * w);
    }
}

/* S(kx, kz) = F(k) D(theta) / k, D = (2/pi) cos^2 within 90 degrees of the wind. */
static double dens(const gr_waves_desc *d, double kx, double kz)
{
    double k = sqrt(kx * kx + kz * kz), a = (double)d->wind_direction * PI / 180.0, c;
    if (k <= 0.0) return 0.0;
    c = (kx * sin(a) - kz * cos(a)) / k;
    if (c <= 0.0) return 0.0;
    return omni(d, k) * (2.0 / PI) * c * c / k;
}

/* V_d and sum of squares of the per-mode variances. */
static double discrete_variance(const gr_waves_desc *d, double *sum_sq)
{
    int n = d->resolution, i, j;
    double dk = 2.0 * PI / (double)d->patch, v = 0.0, q = 0.0;
    for (j = -n / 2 + 1; j < n / 2; j++) {
        for (i = -n / 2 + 1; i < n / 2; i++) {
            double s = dens(d, dk * i, dk * j) * dk * dk;
            v += s;
            q += s * s;
        }
    }
    *sum_sq = q;
    return v;
}

static double patch_mean_h2(const gr_waves *w)
{
    int n = 0, i;
    gr_real p = 0.0f;
    const float *f = gr_waves_patch(w, &n, &p);
    double s = 0.0;
    assert_non_null(f);
    for (i = 0; i < n * n; i++) {
        s += (double)f[i] * (double)f[i];
    }
    return s / ((double)n * n);
}

static void check_variance(gr_wave_spectrum sp, float wind, float patch, int n, double integral)
{
    gr_waves_desc d = base_desc(sp, patch, n);
    double vd, q, mean = 0.0, se, tol;
    const int seeds = 8;
    int s;
    d.wind_speed = wind;
    vd = discrete_variance(&d, &q);
    /* 1: the discrete sum against the continuous integral */
    if (!(fabs(vd - integral) <= 0.03 * integral)) {
        fail_msg("discrete %g vs integral %g: more than 3%% apart", vd, integral);
    }
    /* 2: realisations against the discrete sum. One realisation's mean
     * h^2 is sum_k |H_k|^2; H_k = a_k + conj(b_k) with a, b independent
     * complex Gaussians of variance s_k / 2: |H_k|^2 has variance
     * ~ s_k^2 + (s_k s_-k terms), so sd(mean h^2) <= 2 sqrt(sum s^2). */
    for (s = 0; s < seeds; s++) {
        void *mem = NULL;
        gr_waves *w = make(&d, 100u + (uint32_t)s, &mem);
        gr_waves_update(w, 1.5 * s);
        mean += patch_mean_h2(w) / seeds;
        free(mem);
    }
    se = 2.0 * sqrt(q) / sqrt((double)seeds);
    tol = 5.0 * se + 0.01 * vd;
    if (!(fabs(mean - vd) <= tol)) {
        fail_msg("mean h^2 over %d seeds %g vs expected %g: off by more than %g", seeds, mean, vd,
                 tol);
    }
}

static void test_variance_phillips(void **state)
{
    double u = 10.0, l = u * u / G;
    (void)state;
    /* peak wavelength ~ 2 pi L sqrt(3/2) = 78 m; patch 1000 m; k_max L = 8 */
    check_variance(GR_SPECTRUM_PHILLIPS, 10.0f, 1000.0f, 256, 8.1e-3 * l * l / 4.0);
}

static void test_variance_jonswap(void **state)
{
    gr_waves_desc d = base_desc(GR_SPECTRUM_JONSWAP, 256.0f, 256);
    double integral = 0.0, k, dlk = 1e-4;
    (void)state;
    d.wind_speed = 6.0f;
    /* integral of F(k) dk by the midpoint rule in log k (D integrates to 1) */
    for (k = log(1e-3) + dlk / 2; k < log(1e3); k += dlk) {
        integral += omni(&d, exp(k)) * exp(k) * dlk;
    }
    /* peak ~ 13 m at 20 km fetch; patch 256 m; k_max = 3.1 rad/m */
    check_variance(GR_SPECTRUM_JONSWAP, 6.0f, 256.0f, 256, integral);
}

/* The slope and displacement fields against a Fourier differentiation of
 * the height field done here in double: the spectral derivatives are
 * exact for the band-limited patch, so they agree to float rounding. */
static void dft2(double *re, double *im, int n, int sign)
{
    double *tr = malloc(sizeof(double) * (size_t)n), *ti = malloc(sizeof(double) * (size_t)n);
    int a, b, c, pass;
    for (pass = 0; pass < 2; pass++) {
        for (a = 0; a < n; a++) {
            for (b = 0; b < n; b++) {
                double sr = 0.0, si = 0.0;
                for (c = 0; c < n; c++) {
                    size_t at = pass ? (size_t)c * n + a : (size_t)a * n + c;
                    double ang = sign * 2.0 * PI * (double)((b * c) % n) / n;
                    sr += re[at] * cos(ang) - im[at] * sin(ang);
                    si += re[at] * sin(ang) + im[at] * cos(ang);
                }
                tr[b] = sr;
                ti[b] = si;
            }
            for (b = 0; b < n; b++) {
                size_t at = pass ? (size_t)b * n + a : (size_t)a * n + b;
                re[at] = tr[b];
                im[at] = ti[b];
            }
        }
    }
    free(tr);
    free(ti);
}

static void test_spectral_derivatives(void **state)
{
    gr_waves_desc d = base_desc(GR_SPECTRUM_JONSWAP, 64.0f, 64);
    void *mem = NULL;
    gr_waves *w;
    const float *f;
    int n = 0, r, c, q;
    gr_real p = 0.0f;
    double *hr, *hi, *dr, *di, dk;
    size_t nn;
    (void)state;
    w = make(&d, 5u, &mem);
    gr_waves_update(w, 2.75);
    f = gr_waves_patch(w, &n, &p);
    nn = (size_t)n * n;
    dk = 2.0 * PI / (double)p;
    hr = calloc(nn, sizeof(double));
    hi = calloc(nn, sizeof(double));
    dr = calloc(nn, sizeof(double));
    di = calloc(nn, sizeof(double));
    for (r = 0; r < (int)nn; r++) {
        hr[r] = (double)f[r];
    }
    dft2(hr, hi, n, -1); /* H * n^2 */
    /* fields 1..7 from H: multiplier m(kx, kz), complex (mr, mi) */
    for (q = 1; q < 8; q++) {
        double e = 0.0, ref = 0.0;
        for (r = 0; r < n; r++) {
            for (c = 0; c < n; c++) {
                int i = (c < n / 2) ? c : c - n, j = (r < n / 2) ? r : r - n;
                double kx = dk * i, kz = dk * j, k = sqrt(kx * kx + kz * kz), mr = 0.0, mi = 0.0;
                size_t at = (size_t)r * n + c;
                if (k > 0.0) {
                    switch (q) {
                    case 1: mi = kx; break;             /* dh/dx */
                    case 2: mi = kz; break;             /* dh/dz */
                    case 3: mi = -kx / k; break;        /* Dx */
                    case 4: mi = -kz / k; break;        /* Dz */
                    case 5: mr = kx * kx / k; break;    /* dDx/dx */
                    case 6: mr = kz * kz / k; break;    /* dDz/dz */
                    default: mr = kx * kz / k; break;   /* dDx/dz */
                    }
                }
                dr[at] = (hr[at] * mr - hi[at] * mi) / (double)nn;
                di[at] = (hr[at] * mi + hi[at] * mr) / (double)nn;
            }
        }
        dft2(dr, di, n, 1);
        for (r = 0; r < (int)nn; r++) {
            double g = (double)f[(size_t)q * nn + (size_t)r];
            e += (g - dr[r]) * (g - dr[r]);
            ref += dr[r] * dr[r];
            /* the field is real: the imaginary part vanishes */
            assert_true(fabs(di[r]) <= 1e-9 + 1e-6 * sqrt(ref / (r + 1)));
        }
        if (!(sqrt(e / ref) <= 2e-6)) {
            fail_msg("field %d: relative RMS error %g against the Fourier derivative", q,
                     sqrt(e / ref));
        }
    }
    free(hr);
    free(hi);
    free(dr);
    free(di);
    free(mem);
}

/* x and x + patch: the same height and normal bits (dyadic x, z, patch). */
static void test_periodic(void **state)
{
    gr_waves_desc d = base_desc(GR_SPECTRUM_JONSWAP, 64.0f, 128);
    void *mem = NULL;
    gr_waves *w;
    int i;
    (void)state;
    w = make(&d, 9u, &mem);
    gr_waves_update(w, 4.0);
    gr_test_seed(31);
    for (i = 0; i < 2000; i++) {
        float x = floorf(gr_test_rnds() * 4096.0f) / 64.0f;
        float z = floorf(gr_test_rnds() * 4096.0f) / 64.0f;
        gr_vec3 p0, n0, p1, n1, p2, n2;
        gr_waves_sample(w, x, z, &p0, &n0);
        gr_waves_sample(w, x + 64.0f, z, &p1, &n1);
        gr_waves_sample(w, x, z - 128.0f, &p2, &n2);
        assert_true(p0.y == p1.y && p0.y == p2.y);
        assert_memory_equal(&n0, &n1, sizeof n0);
        assert_memory_equal(&n0, &n2, sizeof n0);
        gr_test_assert_near((double)(p1.x - 64.0f), (double)p0.x, 1e-5);
        gr_test_assert_near((double)(p2.z + 128.0f), (double)p0.z, 1e-4);
        gr_test_assert_near(sqrt((double)n0.x * (double)n0.x + (double)n0.y * (double)n0.y +
                                 (double)n0.z * (double)n0.z),
                            1.0, 3e-7);
    }
    free(mem);
}

/* Same seed: same bits; another seed: another sea; time is a pure function. */
static void test_deterministic(void **state)
{
    gr_waves_desc d = base_desc(GR_SPECTRUM_PHILLIPS, 100.0f, 64);
    void *m1 = NULL, *m2 = NULL, *m3 = NULL;
    gr_waves *a, *b, *c;
    const float *fa, *fb, *fc;
    float *snap;
    size_t bytes = 8u * 64u * 64u * sizeof(float);
    (void)state;
    a = make(&d, 42u, &m1);
    b = make(&d, 42u, &m2);
    c = make(&d, 43u, &m3);
    gr_waves_update(a, 10.5);
    gr_waves_update(b, 10.5);
    gr_waves_update(c, 10.5);
    fa = gr_waves_patch(a, NULL, NULL);
    fb = gr_waves_patch(b, NULL, NULL);
    fc = gr_waves_patch(c, NULL, NULL);
    assert_memory_equal(fa, fb, bytes);
    assert_memory_not_equal(fa, fc, 64u * 64u * sizeof(float));
    /* update(t) depends on t only, not on the previous update */
    snap = malloc(bytes);
    memcpy(snap, fa, bytes);
    gr_waves_update(a, 999.0);
    gr_waves_update(a, 10.5);
    assert_memory_equal(snap, fa, bytes);
    free(snap);
    free(m1);
    free(m2);
    free(m3);
}

/* choppy = 0: no horizontal motion; choppy > 0 moves points toward crests. */
static void test_choppy(void **state)
{
    gr_waves_desc d = base_desc(GR_SPECTRUM_JONSWAP, 64.0f, 64);
    void *m1 = NULL, *m2 = NULL;
    gr_waves *a, *b;
    int i;
    double moved = 0.0;
    (void)state;
    d.choppy = 0.0f;
    a = make(&d, 3u, &m1);
    d.choppy = 1.5f;
    b = make(&d, 3u, &m2);
    for (i = 0; i < 500; i++) {
        float x = 0.173f * (float)i, z = -0.311f * (float)i;
        gr_vec3 pa, pb, na;
        gr_waves_sample(a, x, z, &pa, &na);
        gr_waves_sample(b, x, z, &pb, NULL);
        assert_true(pa.x == x && pa.z == z);
        assert_true(pa.y == pb.y); /* the height is not affected */
        assert_true(na.y > 0.0f);
        moved += fabs((double)(pb.x - x)) + fabs((double)(pb.z - z));
    }
    assert_true(moved > 0.0);
    free(m1);
    free(m2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_variance_phillips),
        cmocka_unit_test(test_variance_jonswap),
        cmocka_unit_test(test_spectral_derivatives),
        cmocka_unit_test(test_periodic),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_choppy),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
