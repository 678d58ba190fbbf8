/*
 * test_gaunt.c - the real Gaunt tensor (sh/gaunt.c) against brute force.
 *
 * The oracle is written here, independently of the library: the real SH
 * basis of docs/sh.md (Sloan 2008, Condon-Shortley phase in P_l^m) from
 * the associated-Legendre recurrence and libm cos/sin, in the SH frame,
 * integrated by a Gauss-Legendre rule in cos(theta) times a uniform rule in
 * phi. For L bands the product of three basis functions is a polynomial of
 * degree <= 3(L-1) with azimuthal frequency <= 3(L-1), so the rules below
 * (24 x 48 points for L <= 8, 32 x 64 for L <= 16) integrate it exactly up
 * to rounding: brute force is a second exact method, not an approximation.
 * A second brute force uses the library's own evaluator gr_sh_eval_d.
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
#define MAXN (GR_SH_MAX_BANDS * GR_SH_MAX_BANDS)
/* FNV-1a of the bytes of the L = 16 table, pinned on x86-64. */
#define GAUNT_HASH_16 0xea04ff78fb0d0e7dULL

/* ---- the independent basis and quadrature ----------------------------------- */

static double fact(int n)
{
    double f = 1.0;
    int k;
    for (k = 2; k <= n; k++) {
        f *= k;
    }
    return f;
}

/* y_k at (cos theta = x, phi) in the SH frame, k < L*L. */
static void ref_basis(int L, double x, double phi, double *y)
{
    double P[GR_SH_MAX_BANDS][GR_SH_MAX_BANDS];
    double s = sqrt((1.0 - x) * (1.0 + x));
    int l, m;
    for (m = 0; m < L; m++) {
        /* P_m^m = (-1)^m (2m-1)!! s^m: the Condon-Shortley phase. */
        double pmm = 1.0;
        for (l = 1; l <= m; l++) {
            pmm *= -(2.0 * l - 1.0) * s;
        }
        P[m][m] = pmm;
        if (m + 1 < L) {
            P[m + 1][m] = x * (2.0 * m + 1.0) * pmm;
        }
        for (l = m + 2; l < L; l++) {
            P[l][m] = ((2.0 * l - 1.0) * x * P[l - 1][m] - (l + m - 1.0) * P[l - 2][m]) / (l - m);
        }
    }
    for (l = 0; l < L; l++) {
        y[l * (l + 1)] = sqrt((2.0 * l + 1.0) / (4.0 * PI)) * P[l][0];
        for (m = 1; m <= l; m++) {
            double K = sqrt((2.0 * l + 1.0) / (4.0 * PI) * fact(l - m) / fact(l + m));
            y[l * (l + 1) + m] = sqrt(2.0) * K * cos(m * phi) * P[l][m];
            y[l * (l + 1) - m] = sqrt(2.0) * K * sin(m * phi) * P[l][m];
        }
    }
}

/* Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n, libm). */
static void gauss_legendre(int n, double *x, double *w)
{
    int i, it, k;
    for (i = 0; i < n; i++) {
        double z = cos(PI * (i + 0.75) / (n + 0.5)), pp = 0.0;
        for (it = 0; it < 100; it++) {
            double p0 = 1.0, p1 = z, z0 = z;
            for (k = 2; k <= n; k++) {
                double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            pp = n * (z * p1 - p0) / (z * z - 1.0);
            z = z0 - p1 / pp;
            if (fabs(z - z0) < 1e-16) {
                break;
            }
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * pp * pp);
    }
}

/* A product rule: nt x np points, basis values y[p * nidx + k] (SH frame,
 * from ref_basis, or from the library when lib is 1), weights w[p]. */
typedef struct rule {
    int n, nidx;
    double *y, *w, *dir; /* dir: SH-frame x, y, z per point */
} rule;

static rule rule_make(int L, int nt, int np, int lib)
{
    rule r;
    double gx[64], gw[64];
    int i, j, p = 0;
    r.nidx = L * L;
    r.n = nt * np;
    r.y = malloc(sizeof(double) * (size_t)r.n * (size_t)r.nidx);
    r.w = malloc(sizeof(double) * (size_t)r.n);
    r.dir = malloc(sizeof(double) * 3 * (size_t)r.n);
    assert_non_null(r.y);
    assert_non_null(r.w);
    assert_non_null(r.dir);
    gauss_legendre(nt, gx, gw);
    for (i = 0; i < nt; i++) {
        for (j = 0; j < np; j++, p++) {
            double phi = 2.0 * PI * (j + 0.5) / np, s = sqrt(1.0 - gx[i] * gx[i]);
            double X = s * cos(phi), Y = s * sin(phi), Z = gx[i];
            r.w[p] = gw[i] * 2.0 * PI / np;
            r.dir[3 * p] = X;
            r.dir[3 * p + 1] = Y;
            r.dir[3 * p + 2] = Z;
            if (lib) {
                /* SH x = world x, SH y = -world z, SH z = world y. */
                gr_sh_eval_d(L, X, Z, -Y, &r.y[(size_t)p * (size_t)r.nidx]);
            } else {
                ref_basis(L, Z, phi, &r.y[(size_t)p * (size_t)r.nidx]);
            }
        }
    }
    return r;
}

static void rule_free(rule *r)
{
    free(r->y);
    free(r->w);
    free(r->dir);
}

static double brute(const rule *r, int i, int j, int k)
{
    double s = 0.0;
    int p;
    for (p = 0; p < r->n; p++) {
        const double *y = &r->y[(size_t)p * (size_t)r->nidx];
        s += r->w[p] * y[i] * y[j] * y[k];
    }
    return s;
}

/* ---- helpers ----------------------------------------------------------------- */

static gr_sh_gaunt_entry *build(int L, size_t *n)
{
    size_t cnt = gr_sh_gaunt_count(L), got = 0;
    gr_sh_gaunt_entry *t = malloc(sizeof *t * (cnt ? cnt : 1));
    gr_error err;
    assert_non_null(t);
    assert_int_equal(gr_sh_gaunt_build(L, t, cnt, &got, &err), GR_OK);
    assert_int_equal(err.code, GR_OK);
    assert_int_equal(got, cnt);
    *n = got;
    return t;
}

static void lm(int idx, int *l, int *m)
{
    int ll = 0;
    while ((ll + 1) * (ll + 1) <= idx) {
        ll++;
    }
    *l = ll;
    *m = idx - ll * (ll + 1);
}

static uint64_t key(int i, int j, int k) { return ((uint64_t)i << 32) | ((uint64_t)j << 16) | (uint64_t)k; }

static const gr_sh_gaunt_entry *find(const gr_sh_gaunt_entry *t, size_t n, int i, int j, int k)
{
    size_t lo = 0, hi = n;
    uint64_t want = key(i, j, k);
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        uint64_t got = key(t[mid].i, t[mid].j, t[mid].k);
        if (got == want) {
            return &t[mid];
        }
        if (got < want) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    return NULL;
}

static int rules_allow(int i, int j, int k)
{
    int l1, m1, l2, m2, l3, m3, a, b, c, neg;
    lm(i, &l1, &m1);
    lm(j, &l2, &m2);
    lm(k, &l3, &m3);
    a = abs(m1);
    b = abs(m2);
    c = abs(m3);
    neg = (m1 < 0) + (m2 < 0) + (m3 < 0);
    return ((l1 + l2 + l3) % 2 == 0) && l3 >= abs(l1 - l2) && l3 <= l1 + l2 &&
           (a == b + c || b == a + c || c == a + b) && (neg % 2 == 0);
}

/* ---- tests ------------------------------------------------------------------- */

/* The oracle's basis pins the convention of docs/sh.md. */
static void test_reference_basis_convention(void **state)
{
    double y[16], X = 0.48, Y = -0.6, Z = 0.64; /* unit */
    double phi = atan2(Y, X), c1 = sqrt(3.0 / (4.0 * PI));
    (void)state;
    ref_basis(4, Z, phi, y);
    gr_test_assert_near(y[0], 0.5 / sqrt(PI), 1e-15);
    gr_test_assert_near(y[1], -c1 * Y, 1e-15);
    gr_test_assert_near(y[2], c1 * Z, 1e-15);
    gr_test_assert_near(y[3], -c1 * X, 1e-15);
    gr_test_assert_near(y[4], 0.5 * sqrt(15.0 / PI) * X * Y, 1e-15);
    gr_test_assert_near(y[5], -0.5 * sqrt(15.0 / PI) * Y * Z, 1e-15);
    gr_test_assert_near(y[6], 0.25 * sqrt(5.0 / PI) * (3.0 * Z * Z - 1.0), 1e-15);
    gr_test_assert_near(y[7], -0.5 * sqrt(15.0 / PI) * X * Z, 1e-15);
    gr_test_assert_near(y[8], 0.25 * sqrt(15.0 / PI) * (X * X - Y * Y), 1e-15);
    gr_test_assert_near(y[9], -0.25 * sqrt(35.0 / (2.0 * PI)) * Y * (3.0 * X * X - Y * Y), 1e-15);
}

/* The library's basis (another file) is the same basis as the oracle's. */
static void test_library_basis_agrees(void **state)
{
    double a[MAXN], b[MAXN];
    int q, k;
    (void)state;
    gr_test_seed(7);
    for (q = 0; q < 200; q++) {
        double X = (double)(double)gr_test_rnds(), Y = (double)(double)gr_test_rnds(), Z = (double)(double)gr_test_rnds();
        double r = sqrt(X * X + Y * Y + Z * Z);
        X /= r;
        Y /= r;
        Z /= r;
        ref_basis(16, Z, atan2(Y, X), a);
        gr_sh_eval_d(16, X, Z, -Y, b);
        for (k = 0; k < 256; k++) {
            gr_test_assert_near(b[k], a[k], 1e-11);
        }
    }
}

static void test_wigner_3j(void **state)
{
    int j1, j2, j3, m1, m2;
    (void)state;
    gr_test_assert_near(gr_sh_wigner_3j(1, 1, 2, 0, 0, 0), sqrt(2.0 / 15.0), 1e-16);
    gr_test_assert_near(gr_sh_wigner_3j(1, 1, 0, 1, -1, 0), 1.0 / sqrt(3.0), 2e-16);
    gr_test_assert_near(gr_sh_wigner_3j(2, 2, 2, 0, 0, 0), -sqrt(2.0 / 35.0), 2e-16);
    assert_true(gr_sh_wigner_3j(1, 1, 1, 0, 0, 0) == 0.0);  /* J odd */
    assert_true(gr_sh_wigner_3j(1, 1, 3, 0, 0, 0) == 0.0);  /* triangle */
    assert_true(gr_sh_wigner_3j(2, 2, 2, 1, 1, 0) == 0.0);  /* m sum */
    assert_true(gr_sh_wigner_3j(20, 20, 20, 0, 0, 0) == 0.0); /* J > 50 */
    /* (j j 0; m -m 0) = (-1)^(j-m) / sqrt(2j+1). */
    for (j1 = 0; j1 <= 16; j1++) {
        for (m1 = -j1; m1 <= j1; m1++) {
            double want = (((j1 - m1) & 1) ? -1.0 : 1.0) / sqrt(2.0 * j1 + 1.0);
            gr_test_assert_near(gr_sh_wigner_3j(j1, j1, 0, m1, -m1, 0), want, 4e-16);
        }
    }
    /* The textbook Racah sum in double (small j, no cancellation worry). */
    for (j1 = 0; j1 <= 5; j1++) {
        for (j2 = 0; j2 <= 5; j2++) {
            for (j3 = abs(j1 - j2); j3 <= j1 + j2; j3++) {
                for (m1 = -j1; m1 <= j1; m1++) {
                    for (m2 = -j2; m2 <= j2; m2++) {
                        int m3 = -m1 - m2, k;
                        double s = 0.0, want;
                        if (abs(m3) > j3) {
                            continue;
                        }
                        for (k = 0; k <= j1 + j2 + j3; k++) {
                            int d[6] = { k, j3 - j2 + k + m1, j3 - j1 + k - m2, j1 + j2 - j3 - k, j1 - k - m1, j2 - k + m2 };
                            int ok = 1, q;
                            double den = 1.0;
                            for (q = 0; q < 6; q++) {
                                ok = ok && d[q] >= 0;
                                den *= ok ? fact(d[q]) : 1.0;
                            }
                            if (ok) {
                                s += ((k & 1) ? -1.0 : 1.0) / den;
                            }
                        }
                        want = (((j1 - j2 - m3) & 1) ? -1.0 : 1.0) *
                               sqrt(fact(j1 + j2 - j3) * fact(j1 - j2 + j3) * fact(-j1 + j2 + j3) / fact(j1 + j2 + j3 + 1)) *
                               sqrt(fact(j1 + m1) * fact(j1 - m1) * fact(j2 + m2) * fact(j2 - m2) * fact(j3 + m3) * fact(j3 - m3)) * s;
                        gr_test_assert_near(gr_sh_wigner_3j(j1, j2, j3, m1, m2, m3), want, 1e-14);
                    }
                }
            }
        }
    }
}

static void test_counts_pinned(void **state)
{
    (void)state;
    assert_int_equal(gr_sh_gaunt_count(1), 1);
    assert_int_equal(gr_sh_gaunt_count(2), 10);
    assert_int_equal(gr_sh_gaunt_count(3), 83);   /* docs/sh.md */
    assert_int_equal(gr_sh_gaunt_count(4), 353);  /* docs/sh.md */
    assert_int_equal(gr_sh_gaunt_count(5), 1158); /* docs/sh.md */
    assert_int_equal(gr_sh_gaunt_count(8), 12868);
    assert_int_equal(gr_sh_gaunt_count(16), 442232);
    assert_int_equal(gr_sh_gaunt_count(0), 0);
    assert_int_equal(gr_sh_gaunt_count(17), 0);
    assert_int_equal(gr_sh_gaunt_count(-3), 0);
}

static void test_build_errors(void **state)
{
    gr_sh_gaunt_entry t[100];
    gr_error err;
    size_t n = 99;
    (void)state;
    assert_int_equal(gr_sh_gaunt_build(0, t, 100, &n, &err), GR_ERANGE);
    assert_int_equal(n, 0);
    assert_int_equal(err.code, GR_ERANGE);
    assert_true(strlen(err.msg) > 0);
    n = 99;
    assert_int_equal(gr_sh_gaunt_build(17, t, 100, &n, NULL), GR_ERANGE);
    assert_int_equal(n, 0);
    assert_int_equal(gr_sh_gaunt_build(3, NULL, 100, &n, &err), GR_EINVAL);
    assert_int_equal(gr_sh_gaunt_build(3, t, 100, NULL, &err), GR_EINVAL);
    n = 99;
    assert_int_equal(gr_sh_gaunt_build(3, t, 82, &n, &err), GR_EINVAL); /* needs 83 */
    assert_int_equal(n, 0);
    assert_int_equal(gr_sh_gaunt_build(3, t, 83, &n, &err), GR_OK);
    assert_int_equal(n, 83);
    assert_int_equal(gr_sh_gaunt_build(2, t, 100, &n, &err), GR_OK);
    assert_int_equal(n, 10);
}

/* Every one of the 64^3 coefficients for L = 8 against brute force:
 * stored entries agree to 1e-12, everything else is 0 to 1e-13. */
static void test_dense_l8_against_brute_force(void **state)
{
    const int L = 8, N = 64;
    size_t n = 0, e;
    gr_sh_gaunt_entry *t = build(L, &n);
    rule r = rule_make(L, 24, 48, 0);
    double *dense = calloc((size_t)N * N * N, sizeof(double));
    double *yy = malloc(sizeof(double) * (size_t)r.n);
    int i, j, k, p, accidental = 0;
    double worst = 0.0;
    (void)state;
    assert_non_null(dense);
    assert_non_null(yy);
    for (e = 0; e < n; e++) {
        dense[((size_t)t[e].i * N + t[e].j) * N + t[e].k] = t[e].c;
    }
    for (i = 0; i < N; i++) {
        for (j = 0; j < N; j++) {
            for (p = 0; p < r.n; p++) {
                yy[p] = r.w[p] * r.y[p * N + i] * r.y[p * N + j];
            }
            for (k = 0; k < N; k++) {
                double s = 0.0, c = dense[((size_t)i * N + j) * N + k];
                for (p = 0; p < r.n; p++) {
                    s += yy[p] * r.y[p * N + k];
                }
                if (fabs(c - s) > worst) {
                    worst = fabs(c - s);
                }
                gr_test_assert_near(c, s, 1e-12);
                if (c == 0.0) {
                    gr_test_assert_near(s, 0.0, 1e-13);
                    accidental += rules_allow(i, j, k);
                } else {
                    assert_true(fabs(s) > 1e-6); /* no near-zero stored */
                }
            }
        }
    }
    print_message("L=8: max |table - brute force| = %.3g; %d allowed-but-zero triples\n", worst,
                  accidental);
    free(yy);
    free(dense);
    rule_free(&r);
    free(t);
}

/* L = 16: every stored entry with i <= j <= k against brute force with the
 * oracle's basis, plus random unstored triples. */
static void test_l16_against_brute_force(void **state)
{
    size_t n = 0, e;
    gr_sh_gaunt_entry *t = build(16, &n);
    rule r = rule_make(16, 32, 64, 0);
    double worst = 0.0;
    int q, allowed_zero = 0;
    (void)state;
    for (e = 0; e < n; e++) {
        if (t[e].i <= t[e].j && t[e].j <= t[e].k) {
            double s = brute(&r, t[e].i, t[e].j, t[e].k);
            if (fabs(s - t[e].c) > worst) {
                worst = fabs(s - t[e].c);
            }
            gr_test_assert_near(t[e].c, s, 1e-12);
        }
    }
    gr_test_seed(16);
    for (q = 0; q < 20000; q++) {
        int i = (int)(gr_test_rnd() * 256.0f), j = (int)(gr_test_rnd() * 256.0f), k = (int)(gr_test_rnd() * 256.0f);
        if (find(t, n, i, j, k) == NULL) {
            gr_test_assert_near(brute(&r, i, j, k), 0.0, 1e-13);
        }
    }
    /* Triples the rules allow but the table leaves out are exact zeros of
     * the 3j symbol Wm: check all of them. */
    {
        int i, j, k;
        for (i = 0; i < 256; i++) {
            for (j = i; j < 256; j++) {
                for (k = j; k < 256; k++) {
                    if (rules_allow(i, j, k) && find(t, n, i, j, k) == NULL) {
                        allowed_zero++;
                        gr_test_assert_near(brute(&r, i, j, k), 0.0, 1e-13);
                    }
                }
            }
        }
    }
    print_message("L=16: max |table - brute force| = %.3g; %d allowed-but-zero triples (i<=j<=k)\n",
                  worst, allowed_zero);
    rule_free(&r);
    free(t);
}

/* The library's evaluator as a third opinion, L = 8. */
static void test_against_library_basis(void **state)
{
    size_t n = 0, e;
    gr_sh_gaunt_entry *t = build(8, &n);
    rule r = rule_make(8, 24, 48, 1);
    (void)state;
    for (e = 0; e < n; e++) {
        gr_test_assert_near(t[e].c, brute(&r, t[e].i, t[e].j, t[e].k), 1e-12);
    }
    rule_free(&r);
    free(t);
}

/* Sorted, unique, all 6 orders present with the same bits, rules hold. */
static void test_order_symmetry_rules(void **state)
{
    size_t n = 0, e;
    gr_sh_gaunt_entry *t = build(16, &n);
    (void)state;
    for (e = 0; e < n; e++) {
        int i = t[e].i, j = t[e].j, k = t[e].k, q;
        int perm[6][3] = { { i, j, k }, { i, k, j }, { j, i, k }, { j, k, i }, { k, i, j }, { k, j, i } };
        assert_int_equal(t[e].pad, 0);
        assert_true(t[e].c != 0.0);
        if (e > 0) {
            assert_true(key(t[e - 1].i, t[e - 1].j, t[e - 1].k) < key(i, j, k));
        }
        assert_true(rules_allow(i, j, k));
        for (q = 0; q < 6; q++) {
            const gr_sh_gaunt_entry *o = find(t, n, perm[q][0], perm[q][1], perm[q][2]);
            assert_non_null(o);
            assert_memory_equal(&o->c, &t[e].c, sizeof(double));
        }
    }
    free(t);
}

/* The real-basis sign rule: with two sines (m1, m2 < 0) and a cosine (m3 >= 0),
 * C(l1 -a, l2 -b, l3 c) = -C(l1 a, l2 b, l3 c) when c = a + b and
 * +C(l1 a, l2 b, l3 c) when c = |a - b|, bit for bit; and one sine alone, or
 * three, always gives 0 (checked by rules_allow above). */
static void test_sine_sign_rule(void **state)
{
    size_t n = 0, e;
    int checked = 0;
    gr_sh_gaunt_entry *t = build(16, &n);
    (void)state;
    for (e = 0; e < n; e++) {
        int l1, m1, l2, m2, l3, m3;
        const gr_sh_gaunt_entry *o;
        lm(t[e].i, &l1, &m1);
        lm(t[e].j, &l2, &m2);
        lm(t[e].k, &l3, &m3);
        if (!(m1 < 0 && m2 < 0 && m3 >= 0)) {
            continue;
        }
        o = find(t, n, gr_sh_index(l1, -m1), gr_sh_index(l2, -m2), t[e].k);
        assert_non_null(o);
        if (m3 == -m1 - m2) {
            assert_true(o->c == -t[e].c);
        } else {
            assert_int_equal(m3, abs(m1 - m2));
            assert_true(o->c == t[e].c);
        }
        checked++;
    }
    assert_true(checked > 1000);
    free(t);
}

static void test_c0jk(void **state)
{
    size_t n = 0, e;
    int rows = 0;
    gr_sh_gaunt_entry *t = build(16, &n);
    (void)state;
    for (e = 0; e < n && t[e].i == 0; e++) {
        assert_int_equal(t[e].j, t[e].k);
        assert_int_equal(t[e].j, rows);
        gr_test_assert_near(t[e].c, 1.0 / sqrt(4.0 * PI), 2e-16);
        rows++;
    }
    assert_int_equal(rows, 256);
    assert_true(gr_sh_gaunt_coeff(0, 0, 0) == t[0].c);
    assert_true(gr_sh_gaunt_coeff(0, 5, 6) == 0.0);
    assert_true(gr_sh_gaunt_coeff(0, 0, 256) == 0.0);
    assert_true(gr_sh_gaunt_coeff(-1, 0, 0) == 0.0);
    /* gr_sh_gaunt_coeff gives the table's bits. */
    for (e = 0; e < n; e += 997) {
        double c = gr_sh_gaunt_coeff(t[e].i, t[e].j, t[e].k);
        assert_memory_equal(&c, &t[e].c, sizeof c);
    }
    free(t);
}

/* Same bits every time, and pinned: the FNV-1a hash of the L = 16 table
 * (on any platform; the aarch64 cross run checks it). */
static void test_bits_pinned(void **state)
{
    size_t n = 0, n2 = 0, b;
    gr_sh_gaunt_entry *t = build(16, &n), *u = build(16, &n2);
    const unsigned char *p = (const unsigned char *)t;
    uint64_t h = 0xcbf29ce484222325ULL;
    (void)state;
    assert_int_equal(n, n2);
    assert_memory_equal(t, u, n * sizeof *t);
    for (b = 0; b < n * sizeof *t; b++) {
        h = (h ^ p[b]) * 0x100000001b3ULL;
    }
    print_message("L=16 table hash %016llx\n", (unsigned long long)h);
    assert_true(h == GAUNT_HASH_16);
    free(t);
    free(u);
}

/* Projects fn (SH frame) on L bands with rule r. */
static void project(const rule *r, int L, double (*fn)(const double *), double *c)
{
    int p, k;
    for (k = 0; k < L * L; k++) {
        c[k] = 0.0;
    }
    for (p = 0; p < r->n; p++) {
        double v = r->w[p] * fn(&r->dir[3 * p]);
        for (k = 0; k < L * L; k++) {
            c[k] += v * r->y[(size_t)p * (size_t)r->nidx + k];
        }
    }
}

static double recon(const rule *r, int p, int L, const double *c)
{
    double s = 0.0;
    int k;
    for (k = 0; k < L * L; k++) {
        s += c[k] * r->y[(size_t)p * (size_t)r->nidx + k];
    }
    return s;
}

/* f of bands 3 times g of bands 4 is of bands 6: its projection on 6 bands
 * is the product exactly. Also: a bigger table gives the same bits. */
static void test_product_exact(void **state)
{
    size_t n6 = 0, n16 = 0;
    gr_sh_gaunt_entry *t6 = build(6, &n6), *t16 = build(16, &n16);
    rule r = rule_make(6, 24, 48, 0);
    double f[36] = { 0 }, g[36] = { 0 }, out[36], out16[36], want[36] = { 0 }, alias[36];
    int k, p, trial;
    (void)state;
    gr_test_seed(3);
    for (trial = 0; trial < 5; trial++) {
        for (k = 0; k < 36; k++) {
            f[k] = (k < 9) ? (double)(double)gr_test_rnds() : 0.0;
            g[k] = (k < 16) ? (double)(double)gr_test_rnds() : 0.0;
            want[k] = 0.0;
        }
        for (p = 0; p < r.n; p++) {
            double v = r.w[p] * recon(&r, p, 6, f) * recon(&r, p, 6, g);
            for (k = 0; k < 36; k++) {
                want[k] += v * r.y[p * 36 + k];
            }
        }
        gr_sh_product(t6, n6, 6, f, g, out);
        gr_sh_product(t16, n16, 6, f, g, out16);
        for (k = 0; k < 36; k++) {
            gr_test_assert_near(out[k], want[k], 1e-13);
        }
        assert_memory_equal(out, out16, sizeof out);
        memcpy(alias, f, sizeof alias);
        gr_sh_product(t6, n6, 6, alias, g, alias); /* out may alias a */
        assert_memory_equal(alias, out, sizeof out);
    }
    rule_free(&r);
    free(t6);
    free(t16);
}

static double fn_a(const double *d) { return exp(d[0]); }
static double fn_b(const double *d) { return 1.0 / (1.5 - d[2]); }
static double fn_c(const double *d) { return (d[0] + d[1]) * (d[0] + d[1]) + cos(3.0 * d[1]); }

/* The triple product of three projected functions against a direct
 * numeric integral of their reconstructions, in double and gr_real, and
 * through the product matrix. */
static void test_triple_product(void **state)
{
    const int L = 5, N = 25;
    size_t n = 0;
    gr_sh_gaunt_entry *t = build(L, &n);
    gr_sh_gaunt_entryf *tf = malloc(sizeof *tf * n);
    rule r = rule_make(L, 24, 48, 0);
    double f[25], g[25], h[25], direct = 0.0, got, M[625], Mg[25], viam = 0.0, fh[25], fh_m[25];
    gr_real ff[25], gf[25], hf[25], Mf[625];
    size_t e;
    int p, i, j;
    (void)state;
    assert_non_null(tf);
    project(&r, L, fn_a, f);
    project(&r, L, fn_b, g);
    project(&r, L, fn_c, h);
    for (p = 0; p < r.n; p++) {
        direct += r.w[p] * recon(&r, p, L, f) * recon(&r, p, L, g) * recon(&r, p, L, h);
    }
    got = gr_sh_triple(t, n, L, f, g, h);
    gr_test_assert_near(got, direct, 1e-13 * fabs(direct));
    print_message("triple: %.17g, direct %.17g\n", got, direct);

    gr_sh_product_matrix(t, n, L, h, M);
    for (i = 0; i < N; i++) {
        Mg[i] = 0.0;
        for (j = 0; j < N; j++) {
            Mg[i] += M[i * N + j] * g[j];
        }
        viam += f[i] * Mg[i];
    }
    gr_test_assert_near(viam, direct, 1e-13 * fabs(direct));
    /* M(h) f is the product f h projected back. */
    gr_sh_product(t, n, L, f, h, fh);
    for (i = 0; i < N; i++) {
        fh_m[i] = 0.0;
        for (j = 0; j < N; j++) {
            fh_m[i] += M[i * N + j] * f[j];
        }
        gr_test_assert_near(fh_m[i], fh[i], 1e-14);
    }

    gr_sh_gaunt_compact(t, n, tf);
    for (e = 0; e < n; e++) {
        assert_int_equal(tf[e].i, t[e].i);
        assert_int_equal(tf[e].j, t[e].j);
        assert_int_equal(tf[e].k, t[e].k);
        assert_true(tf[e].c == (float)t[e].c);
    }
    for (i = 0; i < N; i++) {
        ff[i] = (gr_real)f[i];
        gf[i] = (gr_real)g[i];
        hf[i] = (gr_real)h[i];
    }
    gr_test_assert_near((double)gr_sh_triplef(tf, n, L, ff, gf, hf), direct, 1e-5 * fabs(direct));
    gr_sh_product_matrixf(tf, n, L, hf, Mf);
    gr_test_assert_near((double)gr_sh_bilinearf(Mf, L, ff, gf), direct, 1e-5 * fabs(direct));
    {
        gr_real pf[25];
        gr_sh_productf(tf, n, L, ff, hf, pf);
        for (i = 0; i < N; i++) {
            gr_test_assert_near((double)pf[i], fh[i], 1e-5);
        }
    }
    /* Bad arguments write nothing / give 0. */
    assert_true(gr_sh_triple(t, n, 0, f, g, h) == 0.0);
    assert_true(gr_sh_triple(NULL, n, L, f, g, h) == 0.0);
    Mg[0] = 42.0;
    gr_sh_product(t, n, 17, f, g, Mg);
    assert_true(Mg[0] == 42.0);
    rule_free(&r);
    free(tf);
    free(t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reference_basis_convention),
        cmocka_unit_test(test_library_basis_agrees),
        cmocka_unit_test(test_wigner_3j),
        cmocka_unit_test(test_counts_pinned),
        cmocka_unit_test(test_build_errors),
        cmocka_unit_test(test_dense_l8_against_brute_force),
        cmocka_unit_test(test_l16_against_brute_force),
        cmocka_unit_test(test_against_library_basis),
        cmocka_unit_test(test_order_symmetry_rules),
        cmocka_unit_test(test_sine_sign_rule),
        cmocka_unit_test(test_c0jk),
        cmocka_unit_test(test_bits_pinned),
        cmocka_unit_test(test_product_exact),
        cmocka_unit_test(test_triple_product),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
