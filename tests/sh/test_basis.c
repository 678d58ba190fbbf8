/*
 * test_basis.c - the real SH basis: closed forms for l <= 2 typed in here,
 * orthonormality by a Gauss-Legendre x uniform quadrature computed here
 * (libm), polynomials against the recurrence, the addition theorem, and the
 * argument checks of gr_sh_eval_dir_d (what `grotto sh eval` calls).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "grotto/sh.h"
#include "gr_test.h"

#define PI 3.14159265358979323846
#define NMAX (GR_SH_MAX_BANDS * GR_SH_MAX_BANDS)

/* n-point Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n),
 * independent of the library's. */
static void gauss_legendre(int n, double *x, double *w)
{
    int i, j, it;
    for (i = 0; i < n; i++) {
        double z = cos(PI * (i + 0.75) / (n + 0.5)), dp = 0.0;
        for (it = 0; it < 100; it++) {
            double p0 = 1.0, p1 = z, dz;
            for (j = 2; j <= n; j++) {
                double p2 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p0) / j;
                p0 = p1;
                p1 = p2;
            }
            if (n == 1) {
                p0 = 1.0;
            }
            dp = n * (z * p1 - p0) / (z * z - 1.0);
            dz = p1 / dp;
            z -= dz;
            if (fabs(dz) < 1e-16) {
                break;
            }
        }
        {
            double p0 = 1.0, p1 = z;
            for (j = 2; j <= n; j++) {
                double p2 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p0) / j;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (z * p1 - p0) / (z * z - 1.0);
        }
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

/* The closed forms of Sloan 2008 (appendix A2) for l <= 2, in the SH frame
 * (sx, sy, sz) = world (x, -z, y); out[k]. */
static void closed_forms(double x, double y, double z, double *out)
{
    double sx = x, sy = -z, sz = y;
    out[0] = 0.5 * sqrt(1.0 / PI);
    out[1] = -sqrt(3.0 / (4.0 * PI)) * sy;
    out[2] = sqrt(3.0 / (4.0 * PI)) * sz;
    out[3] = -sqrt(3.0 / (4.0 * PI)) * sx;
    out[4] = 0.5 * sqrt(15.0 / PI) * sx * sy;
    out[5] = -0.5 * sqrt(15.0 / PI) * sy * sz;
    out[6] = 0.25 * sqrt(5.0 / PI) * (3.0 * sz * sz - 1.0);
    out[7] = -0.5 * sqrt(15.0 / PI) * sx * sz;
    out[8] = 0.25 * sqrt(15.0 / PI) * (sx * sx - sy * sy);
}

static void random_unit(double *d)
{
    double n2;
    do {
        d[0] = (double)gr_test_rnds();
        d[1] = (double)gr_test_rnds();
        d[2] = (double)gr_test_rnds();
        n2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    } while (n2 < 1e-3 || n2 > 1.0);
    n2 = sqrt(n2);
    d[0] /= n2;
    d[1] /= n2;
    d[2] /= n2;
}

static void test_closed_forms_world(void **state)
{
    /* Not unit on purpose: gr_sh_eval_dir_d normalises. */
    static const double dirs[][3] = { { 0, 1, 0 },   { 0, -2, 0 },  { 1, 0, 0 },
                                      { 0, 0, -1 },  { 0, 0, 3 },   { 1, 2, 3 },
                                      { -0.3, 0.1, 0.7 }, { 1e-200, 1e-200, -1e-200 },
                                      { 1e300, -1e300, 2e300 } };
    size_t i;
    int k;
    (void)state;
    for (i = 0; i < sizeof dirs / sizeof dirs[0]; i++) {
        double out[9], want[9], x = dirs[i][0], y = dirs[i][1], z = dirs[i][2];
        double m = fmax(fabs(x), fmax(fabs(y), fabs(z))), n;
        x /= m;
        y /= m;
        z /= m;
        n = sqrt(x * x + y * y + z * z);
        closed_forms(x / n, y / n, z / n, want);
        assert_int_equal(gr_sh_eval_dir_d(3, dirs[i][0], dirs[i][1], dirs[i][2], out, NULL), GR_OK);
        for (k = 0; k < 9; k++) {
            gr_test_assert_near(out[k], want[k], 1e-15);
        }
    }
}

/* Pins the sign convention at named world directions. */
static void test_phase_at_axes(void **state)
{
    double y[16], c1 = sqrt(3.0 / (4.0 * PI));
    (void)state;
    gr_sh_eval_d(4, 0.0, 1.0, 0.0, y); /* world up = SH +z: only m = 0 */
    gr_test_assert_near(y[2], c1, 1e-16);
    gr_test_assert_near(y[1], 0.0, 0.0);
    gr_test_assert_near(y[3], 0.0, 0.0);
    gr_test_assert_near(y[12], sqrt(7.0 / (4.0 * PI)), 1e-15);
    gr_sh_eval_d(2, 1.0, 0.0, 0.0, y); /* world +x = SH +x: y_11 = -c1 */
    gr_test_assert_near(y[3], -c1, 1e-16);
    gr_sh_eval_d(2, 0.0, 0.0, -1.0, y); /* world -z = SH +y: y_1-1 = -c1 */
    gr_test_assert_near(y[1], -c1, 1e-16);
    gr_sh_eval_d(2, 0.0, 0.0, 1.0, y);
    gr_test_assert_near(y[1], c1, 1e-16);
}

static void check_orthonormal(int L, int use_rec)
{
    double gx[64], gw[64], gram[NMAX * NMAX];
    int nt = L + 2, np = 2 * L + 2, i, j, a, b, n = L * L;
    memset(gram, 0, sizeof gram);
    gauss_legendre(nt, gx, gw);
    for (i = 0; i < nt; i++) {
        for (j = 0; j < np; j++) {
            double phi = 2.0 * PI * (j + 0.5) / np, st = sqrt(1.0 - gx[i] * gx[i]);
            double w = gw[i] * 2.0 * PI / np, y[NMAX];
            /* SH (st cos, st sin, ct) -> world (x, y, z) = (sx, sz, -sy) */
            double x = st * cos(phi), yy = gx[i], z = -st * sin(phi);
            if (use_rec) {
                gr_sh_eval_rec_d(L, x, yy, z, y);
            } else {
                gr_sh_eval_d(L, x, yy, z, y);
            }
            for (a = 0; a < n; a++) {
                for (b = 0; b < n; b++) {
                    gram[a * n + b] += w * y[a] * y[b];
                }
            }
        }
    }
    for (a = 0; a < n; a++) {
        for (b = 0; b < n; b++) {
            gr_test_assert_near(gram[a * n + b], (a == b) ? 1.0 : 0.0, 1e-12);
        }
    }
}

static void test_orthonormal_double(void **state)
{
    int L;
    (void)state;
    for (L = 1; L <= 8; L++) {
        check_orthonormal(L, 0);
    }
    /* and the recurrence alone up to the maximum */
    for (L = 1; L <= GR_SH_MAX_BANDS; L++) {
        check_orthonormal(L, 1);
    }
}

static void test_orthonormal_float(void **state)
{
    double gx[16], gw[16];
    int L = 6, nt = 8, np = 14, i, j, a, b, n = 36;
    static double gram[36 * 36];
    (void)state;
    memset(gram, 0, sizeof gram);
    gauss_legendre(nt, gx, gw);
    for (i = 0; i < nt; i++) {
        for (j = 0; j < np; j++) {
            double phi = 2.0 * PI * (j + 0.5) / np, st = sqrt(1.0 - gx[i] * gx[i]);
            double w = gw[i] * 2.0 * PI / np;
            gr_real y[36];
            gr_sh_eval_f(L, gr_v3((float)(st * cos(phi)), (float)gx[i], (float)(-st * sin(phi))), y);
            for (a = 0; a < n; a++) {
                for (b = 0; b < n; b++) {
                    gram[a * n + b] += w * (double)y[a] * (double)y[b];
                }
            }
        }
    }
    for (a = 0; a < n; a++) {
        for (b = 0; b < n; b++) {
            gr_test_assert_near(gram[a * n + b], (a == b) ? 1.0 : 0.0, 2e-6);
        }
    }
}

static void test_poly_matches_recurrence(void **state)
{
    int i, L, k;
    double worst_d = 0.0, worst_f = 0.0, worst_rf = 0.0;
    (void)state;
    gr_test_seed(11);
    for (i = 0; i < 20000; i++) {
        double d[3], p[NMAX], r[NMAX];
        gr_real pf[NMAX], rf[NMAX];
        gr_vec3 df;
        random_unit(d);
        if (i < 6) { /* the axes too, where sin(theta) = 0 */
            d[0] = d[1] = d[2] = 0.0;
            d[i / 2] = (i % 2) ? -1.0 : 1.0;
        }
        df = gr_v3((float)d[0], (float)d[1], (float)d[2]);
        L = 1 + (i % GR_SH_POLY_MAX_BANDS);
        gr_sh_eval_poly_d(L, d[0], d[1], d[2], p);
        gr_sh_eval_poly_f(L, df, pf);
        gr_sh_eval_rec_d(GR_SH_MAX_BANDS, d[0], d[1], d[2], r);
        for (k = 0; k < L * L; k++) {
            worst_d = fmax(worst_d, fabs(p[k] - r[k]));
        }
        /* float against double at the float direction */
        gr_sh_eval_rec_d(GR_SH_MAX_BANDS, (double)df.x, (double)df.y, (double)df.z, r);
        for (k = 0; k < L * L; k++) {
            worst_f = fmax(worst_f, fabs((double)pf[k] - r[k]));
        }
        gr_sh_eval_rec_f(GR_SH_MAX_BANDS, df, rf);
        for (k = 0; k < NMAX; k++) {
            worst_rf = fmax(worst_rf, fabs((double)rf[k] - r[k]));
        }
    }
    print_message("max |poly - rec|: double %.3g, float %.3g; float rec (L=16) %.3g\n",
                  worst_d, worst_f, worst_rf);
    assert_true(worst_d <= 1e-14);
    assert_true(worst_f <= 1e-6);
    assert_true(worst_rf <= 1e-5);
}

/* gr_sh_eval_d is the polynomial for L <= 6 and the recurrence above, bit
 * for bit; both truncate consistently (a smaller L gives a prefix). */
static void test_dispatch_and_prefix(void **state)
{
    double d[3], a[NMAX], b[NMAX];
    int L;
    (void)state;
    gr_test_seed(5);
    random_unit(d);
    for (L = 1; L <= GR_SH_MAX_BANDS; L++) {
        memset(a, 0, sizeof a);
        memset(b, 0, sizeof b);
        gr_sh_eval_d(L, d[0], d[1], d[2], a);
        if (L <= GR_SH_POLY_MAX_BANDS) {
            gr_sh_eval_poly_d(L, d[0], d[1], d[2], b);
        } else {
            gr_sh_eval_rec_d(L, d[0], d[1], d[2], b);
        }
        assert_memory_equal(a, b, sizeof a);
        gr_sh_eval_rec_d(GR_SH_MAX_BANDS, d[0], d[1], d[2], b);
        if (L > GR_SH_POLY_MAX_BANDS) {
            assert_memory_equal(a, b, sizeof(double) * (size_t)(L * L));
        }
    }
}

static void test_addition_theorem(void **state)
{
    int i, l, m;
    (void)state;
    gr_test_seed(3);
    for (i = 0; i < 500; i++) {
        double a[3], b[3], ya[NMAX], yb[NMAX], t;
        random_unit(a);
        random_unit(b);
        t = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        gr_sh_eval_d(GR_SH_MAX_BANDS, a[0], a[1], a[2], ya);
        gr_sh_eval_d(GR_SH_MAX_BANDS, b[0], b[1], b[2], yb);
        for (l = 0; l < GR_SH_MAX_BANDS; l++) {
            double s = 0.0;
            for (m = -l; m <= l; m++) {
                s += ya[l * (l + 1) + m] * yb[l * (l + 1) + m];
            }
            gr_test_assert_near(s, (2.0 * l + 1.0) / (4.0 * PI) * legendre(l, t), 1e-13);
        }
        /* the polynomials too */
        gr_sh_eval_poly_d(6, a[0], a[1], a[2], ya);
        gr_sh_eval_poly_d(6, b[0], b[1], b[2], yb);
        for (l = 0; l < 6; l++) {
            double s = 0.0;
            for (m = -l; m <= l; m++) {
                s += ya[l * (l + 1) + m] * yb[l * (l + 1) + m];
            }
            gr_test_assert_near(s, (2.0 * l + 1.0) / (4.0 * PI) * legendre(l, t), 1e-14);
        }
    }
}

static void test_eval_dir_errors(void **state)
{
    double out[4] = { 7, 7, 7, 7 };
    gr_error err;
    (void)state;
    assert_int_equal(gr_sh_eval_dir_d(2, 0, 0, 0, out, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "zero"));
    assert_int_equal(gr_sh_eval_dir_d(2, (double)NAN, 0, 1, out, &err), GR_EINVAL);
    assert_int_equal(gr_sh_eval_dir_d(2, 0, (double)INFINITY, 1, out, &err), GR_EINVAL);
    assert_int_equal(gr_sh_eval_dir_d(0, 0, 1, 0, out, &err), GR_EINVAL);
    assert_int_equal(gr_sh_eval_dir_d(GR_SH_MAX_BANDS + 1, 0, 1, 0, out, &err), GR_EINVAL);
    assert_int_equal(gr_sh_eval_dir_d(2, 0, 1, 0, NULL, &err), GR_EINVAL);
    assert_true(out[0] == 7.0 && out[3] == 7.0); /* untouched */
    assert_int_equal(gr_sh_eval_dir_d(GR_SH_MAX_BANDS, 0, 1, 0, NULL, NULL), GR_EINVAL);
    /* L out of range in the void evaluators writes nothing */
    gr_sh_eval_d(0, 0, 1, 0, out);
    gr_sh_eval_d(GR_SH_MAX_BANDS + 1, 0, 1, 0, out);
    gr_sh_eval_poly_d(GR_SH_POLY_MAX_BANDS + 1, 0, 1, 0, out);
    assert_true(out[0] == 7.0);
}

/* What `grotto sh eval 3 0 1 0` must print first (tests/cli/run.sh). */
static void test_cli_value(void **state)
{
    double out[9];
    (void)state;
    assert_int_equal(gr_sh_eval_dir_d(3, 0, 1, 0, out, NULL), GR_OK);
    assert_true(out[0] == 0.28209479177387814);
    gr_test_assert_near(out[6], 0.5 * sqrt(5.0 / PI), 1e-15);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_closed_forms_world),
        cmocka_unit_test(test_phase_at_axes),
        cmocka_unit_test(test_orthonormal_double),
        cmocka_unit_test(test_orthonormal_float),
        cmocka_unit_test(test_poly_matches_recurrence),
        cmocka_unit_test(test_dispatch_and_prefix),
        cmocka_unit_test(test_addition_theorem),
        cmocka_unit_test(test_eval_dir_errors),
        cmocka_unit_test(test_cli_value),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
