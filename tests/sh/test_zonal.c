/*
 * test_zonal.c - zonal functions against numeric projection (HG, clamped
 * cosine, caps), rotation and Funk-Hecke convolution, windows and the
 * minimum of a reconstruction.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "grotto/sh.h"
#include "gr_test.h"

#define PI 3.14159265358979323846
#define NMAX (GR_SH_MAX_BANDS * GR_SH_MAX_BANDS)

/* Gauss-Legendre on [-1, 1], computed here (Newton on P_n). */
static void gauss_legendre(int n, double *x, double *w)
{
    int i, j, it;
    for (i = 0; i < n; i++) {
        double z = cos(PI * (i + 0.75) / (n + 0.5)), dp = 0.0, p0 = 1.0, p1 = z;
        for (it = 0; it < 100; it++) {
            double dz;
            p0 = 1.0;
            p1 = z;
            for (j = 2; j <= n; j++) {
                double p2 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p0) / j;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (z * p1 - p0) / (z * z - 1.0);
            dz = p1 / dp;
            z -= dz;
            if (fabs(dz) < 1e-16) {
                break;
            }
        }
        p0 = 1.0;
        p1 = z;
        for (j = 2; j <= n; j++) {
            double p2 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p0) / j;
            p0 = p1;
            p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1.0);
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
}

static double legendre(int l, double t)
{
    double p0 = 1.0, p1 = t;
    int n;
    if (l == 0) {
        return 1.0;
    }
    for (n = 1; n < l; n++) {
        double p2 = ((2.0 * n + 1.0) * t * p1 - n * p0) / (n + 1.0);
        p0 = p1;
        p1 = p2;
    }
    return p1;
}

static double kl(int l) { return sqrt((2.0 * l + 1.0) / (4.0 * PI)); }

/* z_l = 2 pi K_l integral_a^b h(t) P_l(t) dt by an n-point rule on [a, b]. */
static double zonal_numeric(double (*h)(double, double), double par, int l, double a, double b,
                            int n)
{
    static double x[2048], w[2048];
    double s = 0.0;
    int i;
    gauss_legendre(n, x, w);
    for (i = 0; i < n; i++) {
        double t = 0.5 * (a + b) + 0.5 * (b - a) * x[i];
        s += 0.5 * (b - a) * w[i] * h(t, par) * legendre(l, t);
    }
    return 2.0 * PI * kl(l) * s;
}

static double hg(double t, double g)
{
    return (1.0 - g * g) / (4.0 * PI * pow(1.0 + g * g - 2.0 * g * t, 1.5));
}

static double ramp(double t, double unused)
{
    (void)unused;
    return t;
}

static double one(double t, double unused)
{
    (void)t;
    (void)unused;
    return 1.0;
}

static void test_hg(void **state)
{
    static const double gs[] = { 0.0, 0.3, 0.8, -0.5, 0.95 };
    double z[GR_SH_MAX_BANDS];
    size_t i;
    int l;
    (void)state;
    for (i = 0; i < sizeof gs / sizeof gs[0]; i++) {
        gr_sh_zonal_hg(GR_SH_MAX_BANDS, gs[i], z);
        /* normalised: integral p dw = sqrt(4 pi) z_0 = 1 */
        gr_test_assert_near(sqrt(4.0 * PI) * z[0], 1.0, 1e-15);
        for (l = 0; l < GR_SH_MAX_BANDS; l++) {
            gr_test_assert_near(z[l], zonal_numeric(hg, gs[i], l, -1.0, 1.0, 1500), 1e-11);
        }
    }
    z[0] = 5.0;
    gr_sh_zonal_hg(4, 1.0, z); /* g out of range: nothing written */
    gr_sh_zonal_hg(4, (double)NAN, z);
    assert_true(z[0] == 5.0);
}

/* The 3-D projection (library Gauss rule) of HG about world y: only the
 * m = 0 coefficients, equal to the closed form. */
typedef struct hgp {
    double g;
} hgp;

static void hg_fn(void *ud, const double *d, double *v) { v[0] = hg(d[1], ((const hgp *)ud)->g); }

static void test_hg_projected_3d(void **state)
{
    int L = 6, nt = 64, np = 16, l, m;
    size_t n = (size_t)(nt * np);
    double *dirs = malloc(sizeof(double) * 3 * n), *w = malloc(sizeof(double) * n);
    double c[36], z[6];
    hgp p = { 0.6 };
    (void)state;
    assert_int_equal(gr_sh_dirs_gauss(GR_SH_SPHERE, nt, np, dirs, w, NULL), GR_OK);
    assert_int_equal(gr_sh_project_fn_d(L, n, dirs, w, hg_fn, &p, 1, c, NULL), GR_OK);
    gr_sh_zonal_hg(L, p.g, z);
    for (l = 0; l < L; l++) {
        for (m = -l; m <= l; m++) {
            gr_test_assert_near(c[l * (l + 1) + m], (m == 0) ? z[l] : 0.0, 1e-12);
        }
    }
    free(dirs);
    free(w);
}

static void test_clamped_cos(void **state)
{
    double z[GR_SH_MAX_BANDS], e[4];
    int l;
    (void)state;
    gr_sh_zonal_clamped_cos(GR_SH_MAX_BANDS, z);
    for (l = 0; l < GR_SH_MAX_BANDS; l++) {
        /* the kernel is a polynomial on [0, 1] and 0 below: exact */
        gr_test_assert_near(z[l], zonal_numeric(ramp, 0.0, l, 0.0, 1.0, 16), 1e-14);
    }
    /* Ramamoorthi & Hanrahan 2001: A_0 = pi, A_1 = 2 pi / 3, A_2 = pi / 4,
     * A_3 = 0, A_4 = -pi / 24 with A_l = sqrt(4 pi / (2l + 1)) z_l */
    gr_test_assert_near(sqrt(4.0 * PI) * z[0], PI, 1e-15);
    gr_test_assert_near(sqrt(4.0 * PI / 3.0) * z[1], 2.0 * PI / 3.0, 1e-15);
    gr_test_assert_near(sqrt(4.0 * PI / 5.0) * z[2], PI / 4.0, 1e-15);
    gr_test_assert_near(z[3], 0.0, 0.0);
    gr_test_assert_near(sqrt(4.0 * PI / 9.0) * z[4], -PI / 24.0, 1e-15);
    /* irradiance from a constant radiance 1 is pi */
    {
        double f[4] = { sqrt(4.0 * PI), 0, 0, 0 };
        gr_sh_convolve_d(2, f, z, e);
        gr_test_assert_near(gr_sh_reconstruct_d(2, e, 0.3, 0.2, -0.9327379053), PI, 1e-12);
    }
}

static void test_cap(void **state)
{
    static const double cs[] = { 0.0, 0.5, 0.866, -0.3, 1.0, -1.0 };
    double z[GR_SH_MAX_BANDS];
    size_t i;
    int l;
    (void)state;
    for (i = 0; i < sizeof cs / sizeof cs[0]; i++) {
        gr_sh_zonal_cap(GR_SH_MAX_BANDS, cs[i], z);
        for (l = 0; l < GR_SH_MAX_BANDS; l++) {
            gr_test_assert_near(z[l], zonal_numeric(one, 0.0, l, cs[i], 1.0, 16), 1e-14);
        }
    }
}

/* Rotating HG to axis a and evaluating at b gives the truncated series
 * sum_l (2l + 1) / (4 pi) g^l P_l(a . b). */
static void test_rotate(void **state)
{
    double z[8], f[64], a[3] = { 0.48, 0.6, -0.64 }, b[3] = { -0.8, 0.36, 0.48 };
    double t = a[0] * b[0] + a[1] * b[1] + a[2] * b[2], want = 0.0, g = 0.7;
    gr_real zf[8], ff[64];
    int l, k;
    (void)state;
    gr_sh_zonal_hg(8, g, z);
    gr_sh_zonal_rotate_d(8, z, a[0], a[1], a[2], f);
    for (l = 0; l < 8; l++) {
        want += (2.0 * l + 1.0) / (4.0 * PI) * pow(g, l) * legendre(l, t);
    }
    gr_test_assert_near(gr_sh_reconstruct_d(8, f, b[0], b[1], b[2]), want, 1e-14);
    /* to world up it is the zonal function itself */
    gr_sh_zonal_rotate_d(8, z, 0.0, 1.0, 0.0, f);
    for (l = 0; l < 8; l++) {
        for (k = l * l; k < (l + 1) * (l + 1); k++) {
            gr_test_assert_near(f[k], (k == l * (l + 1)) ? z[l] : 0.0, 1e-15);
        }
    }
    /* float */
    for (l = 0; l < 8; l++) {
        zf[l] = (float)z[l];
    }
    gr_sh_zonal_rotate_d(8, z, a[0], a[1], a[2], f);
    gr_sh_zonal_rotate_f(8, zf, gr_v3((float)a[0], (float)a[1], (float)a[2]), ff);
    for (k = 0; k < 64; k++) {
        gr_test_assert_near((double)ff[k], f[k], 2e-6);
    }
}

/* Convolution = the spherical integral, numerically: (f * h)(n) =
 * integral f(w) h(n . w) dw for a random band-limited f and the HG kernel. */
typedef struct conv {
    const double *f;
    double n[3], g;
} conv;

static void conv_fn(void *ud, const double *d, double *v)
{
    const conv *c = ud;
    v[0] = gr_sh_reconstruct_d(5, c->f, d[0], d[1], d[2]) *
           hg(c->n[0] * d[0] + c->n[1] * d[1] + c->n[2] * d[2], c->g);
}

static void test_convolve(void **state)
{
    int nt = 96, np = 96, k;
    size_t n = (size_t)(nt * np);
    double *dirs = malloc(sizeof(double) * 3 * n), *w = malloc(sizeof(double) * n);
    double f[25], h[5], out[25], integral[1];
    gr_real ff[25], hf[5], of[25];
    conv c;
    (void)state;
    gr_test_seed(2);
    for (k = 0; k < 25; k++) {
        f[k] = (double)gr_test_rnds();
        ff[k] = (float)f[k];
    }
    gr_sh_zonal_hg(5, 0.4, h);
    gr_sh_convolve_d(5, f, h, out);
    c.f = f;
    c.g = 0.4;
    c.n[0] = 0.0;
    c.n[1] = 0.6;
    c.n[2] = 0.8;
    assert_int_equal(gr_sh_dirs_gauss(GR_SH_SPHERE, nt, np, dirs, w, NULL), GR_OK);
    assert_int_equal(gr_sh_project_fn_d(1, n, dirs, w, conv_fn, &c, 1, integral, NULL), GR_OK);
    /* integral = c_0 / y_0 */
    gr_test_assert_near(integral[0] * sqrt(4.0 * PI),
                        gr_sh_reconstruct_d(5, out, c.n[0], c.n[1], c.n[2]), 1e-10);
    for (k = 0; k < 5; k++) {
        hf[k] = (float)h[k];
    }
    gr_sh_convolve_f(5, ff, hf, of);
    for (k = 0; k < 25; k++) {
        gr_test_assert_near((double)of[k], out[k], 1e-6);
    }
    gr_sh_convolve_d(5, f, h, f); /* in place */
    assert_memory_equal(f, out, sizeof out);
    free(dirs);
    free(w);
}

static void test_window_factors(void **state)
{
    double w[8];
    int l;
    (void)state;
    gr_sh_window_factors(GR_SH_WINDOW_NONE, 8, w);
    for (l = 0; l < 8; l++) {
        assert_true(w[l] == 1.0);
    }
    gr_sh_window_factors(GR_SH_WINDOW_HANNING, 8, w);
    for (l = 0; l < 8; l++) {
        gr_test_assert_near(w[l], 0.5 * (1.0 + cos(PI * l / 8.0)), 1e-15);
    }
    gr_sh_window_factors(GR_SH_WINDOW_LANCZOS, 8, w);
    assert_true(w[0] == 1.0);
    for (l = 1; l < 8; l++) {
        gr_test_assert_near(w[l], sin(PI * l / 8.0) / (PI * l / 8.0), 1e-15);
        assert_true(w[l] < w[l - 1]);
    }
    w[0] = 9.0;
    gr_sh_window_factors((gr_sh_window)9, 8, w);
    assert_true(w[0] == 9.0);
}

static void test_min_value(void **state)
{
    double c[16] = { 0 }, d[3];
    (void)state;
    c[2] = 1.0; /* y_10 = K_1 world y: minimum -K_1 at world -y */
    gr_test_assert_near(gr_sh_min_value(2, c, 64, d), -kl(1), 1e-15);
    gr_test_assert_near(d[1], -1.0, 1e-12);
    c[2] = 0.0;
    c[3] = 1.0; /* y_11 = -K_1 world x: minimum at world +x */
    gr_test_assert_near(gr_sh_min_value(2, c, 64, d), -kl(1), 1e-15);
    gr_test_assert_near(d[0], 1.0, 1e-9);
    /* the refinement finds minima between grid points: y_1-1 = K_1 world z
     * ... rotated off the grid: f = K_1 (d . u) for a generic unit u */
    {
        double u[3] = { 0.267261241912424, 0.534522483824849, 0.801783725737273 };
        c[3] = -u[0] / 1.0;
        c[2] = u[1];
        c[1] = u[2];
        gr_test_assert_near(gr_sh_min_value(2, c, 8, d), -kl(1), 1e-13);
        gr_test_assert_near(d[0], -u[0], 1e-6);
        gr_test_assert_near(d[1], -u[1], 1e-6);
        gr_test_assert_near(d[2], -u[2], 1e-6);
    }
    assert_true(gr_sh_min_value(2, c, 7, NULL) == 0.0);
    assert_true(gr_sh_min_value(0, c, 64, NULL) == 0.0);
}

/* A sharp edge (the hemisphere, and a 30-degree cave-mouth cone) rings
 * below zero; both windows make the minimum less negative. */
static void test_windows_reduce_ringing(void **state)
{
    static const double cs[] = { 0.0, 0.8660254037844386 };
    size_t i;
    int L;
    (void)state;
    for (i = 0; i < 2; i++) {
        for (L = 3; L <= 8; L++) {
            double z[8], f[64], wf[8], mn[3];
            int kind, l;
            gr_sh_zonal_cap(L, cs[i], z);
            for (kind = 0; kind < 3; kind++) {
                memset(f, 0, sizeof f);
                for (l = 0; l < L; l++) {
                    f[l * (l + 1)] = z[l];
                }
                gr_sh_window_factors((gr_sh_window)kind, L, wf);
                gr_sh_window_apply_d(L, wf, f);
                mn[kind] = gr_sh_min_value(L, f, 128, NULL);
            }
            assert_true(mn[0] < -1e-3);
            assert_true(mn[1] > mn[0]);
            assert_true(mn[2] > mn[0]);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hg),
        cmocka_unit_test(test_hg_projected_3d),
        cmocka_unit_test(test_clamped_cos),
        cmocka_unit_test(test_cap),
        cmocka_unit_test(test_rotate),
        cmocka_unit_test(test_convolve),
        cmocka_unit_test(test_window_factors),
        cmocka_unit_test(test_min_value),
        cmocka_unit_test(test_windows_reduce_ringing),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
