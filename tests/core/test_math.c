/*
 * test_math.c - accuracy and special values of grotto's own math
 * (src/core/math.c) against libm.
 *
 * Float functions are compared with the double libm result, double
 * functions with the long double one (80-bit on x86-64; on targets where
 * long double is double the double bounds are only checked loosely, see
 * REF_IS_EXACT). The error is |result - reference| in units of the last
 * place of the format at the reference's magnitude. Each function is
 * sampled with a uniform sweep over the bit patterns of its domain, random
 * bit patterns, and hard cases; the maximum is asserted against the bound
 * documented in docs/math.md and printed as a table.
 */
#include <float.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "../../src/core/core_int.h"
#include "grotto/core.h"

/* Long double must be wider than double for the double references. */
#define REF_IS_EXACT (LDBL_MANT_DIG > DBL_MANT_DIG)
#define D_INF ((double)INFINITY)
#define D_NAN ((double)NAN)

static uint64_t rng_state = 12345;
static uint64_t rnd(void)
{
    rng_state += 0x9e3779b97f4a7c15ULL;
    return gr_hash64(rng_state);
}

static float f_of(uint32_t u)
{
    float f;
    memcpy(&f, &u, 4);
    return f;
}
static uint32_t bits_f(float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    return u;
}
static double d_of(uint64_t u)
{
    double f;
    memcpy(&f, &u, 8);
    return f;
}
static uint64_t bits_d(double f)
{
    uint64_t u;
    memcpy(&u, &f, 8);
    return u;
}

/* ulp error of a float result against an (almost exact) double reference */
static double ulp_err_f(float got, double ref)
{
    int e;
    double ulp;
    if (isnan(ref)) {
        return isnan(got) ? 0.0 : 1e9;
    }
    if (isinf(ref) || fabs(ref) > (double)FLT_MAX) {
        if (isinf(got) && (got > 0.0f) == (ref > 0.0)) {
            return 0.0;
        }
        /* rounds to FLT_MAX when below the overflow threshold */
        ref = (ref > 0.0) ? (double)FLT_MAX : -(double)FLT_MAX;
    }
    if (isnan(got) || isinf(got)) {
        return 1e9;
    }
    frexp(ref, &e);
    ulp = ldexp(1.0, ((e - 24) < -149) ? -149 : (e - 24));
    return fabs((double)got - ref) / ulp;
}

static double ulp_err_d(double got, long double ref)
{
    int e;
    long double ulp;
    if (isnan(ref)) {
        return isnan(got) ? 0.0 : 1e9;
    }
    if (isinf(ref) || fabsl(ref) > (long double)DBL_MAX) {
        if (isinf(got) && (got > 0.0) == (ref > 0.0L)) {
            return 0.0;
        }
        ref = (ref > 0.0L) ? (long double)DBL_MAX : -(long double)DBL_MAX;
    }
    if (isnan(got) || isinf(got)) {
        return 1e9;
    }
    frexpl(ref, &e);
    ulp = ldexpl(1.0L, ((e - 53) < -1074) ? -1074 : (e - 53));
    return (double)(fabsl((long double)got - ref) / ulp);
}

typedef struct stat {
    const char *name;
    double max_ulp;
    double worst_x, worst_y;
    long n;
} stat;

static stat table[32];
static int ntable;

static stat *new_stat(const char *name)
{
    stat *s = &table[ntable++];
    s->name = name;
    s->max_ulp = 0.0;
    s->n = 0;
    return s;
}

static void note(stat *s, double err, double x, double y)
{
    s->n++;
    if (err > s->max_ulp) {
        s->max_ulp = err;
        s->worst_x = x;
        s->worst_y = y;
    }
}

/* ---- one-argument functions ------------------------------------------- */

typedef float (*fn_f)(float);
typedef double (*ref_f)(double);
typedef double (*fn_d)(double);
typedef long double (*ref_d)(long double);

static void check_f(stat *s, fn_f f, ref_f r, float x)
{
    note(s, ulp_err_f(f(x), r((double)x)), (double)x, 0.0);
}

/* n points evenly spread over the bit patterns of [a, b] (same sign), plus
 * n/4 random ones. */
static void sweep_f(stat *s, fn_f f, ref_f r, float a, float b, long n)
{
    uint32_t ua = bits_f(a), ub = bits_f(b), lo, hi;
    long i;
    lo = (ua < ub) ? ua : ub;
    hi = (ua < ub) ? ub : ua;
    for (i = 0; i <= n; i++) {
        uint32_t u = lo + (uint32_t)(((uint64_t)(hi - lo) * (uint64_t)i) / (uint64_t)n);
        check_f(s, f, r, f_of(u));
    }
    for (i = 0; i < n / 4; i++) {
        uint32_t u = lo + (uint32_t)(rnd() % ((uint64_t)(hi - lo) + 1u));
        check_f(s, f, r, f_of(u));
    }
}

static void check_d(stat *s, fn_d f, ref_d r, double x)
{
    note(s, ulp_err_d(f(x), r((long double)x)), x, 0.0);
}

static void sweep_d(stat *s, fn_d f, ref_d r, double a, double b, long n)
{
    uint64_t ua = bits_d(a), ub = bits_d(b), lo, hi, span;
    long i;
    lo = (ua < ub) ? ua : ub;
    hi = (ua < ub) ? ub : ua;
    span = hi - lo;
    for (i = 0; i <= n; i++) {
        uint64_t u = lo + (uint64_t)(((long double)span * (long double)i) / (long double)n);
        if (u > hi) {
            u = hi;
        }
        check_d(s, f, r, d_of(u));
    }
    for (i = 0; i < n / 4; i++) {
        check_d(s, f, r, d_of(lo + (rnd() % (span + 1u))));
    }
}

/* Bounds documented in docs/math.md (max ulp over the domain). */
#define BOUND_F 1.0
#define BOUND_D 1.0

static void report(const stat *s, double bound)
{
    print_message("  %-8s %9ld pts  max %.3f ulp  (at x=%.9g y=%.9g)\n", s->name, s->n, s->max_ulp,
                  s->worst_x, s->worst_y);
    assert_true(s->max_ulp <= bound);
}

/* hard cases for the trig reduction: floats/doubles nearest k pi/2 */
static void near_pio2_f(stat *s, fn_f f, ref_f r, long kmax)
{
    long k;
    for (k = 1; k <= kmax; k++) {
        float c = (float)((double)k * 1.57079632679489661923);
        int d;
        for (d = -2; d <= 2; d++) {
            float x = f_of(bits_f(c) + (uint32_t)d);
            check_f(s, f, r, x);
            check_f(s, f, r, -x);
        }
    }
}

static void near_pio2_d(stat *s, fn_d f, ref_d r, long kmax, long step)
{
    long k;
    for (k = 1; k <= kmax; k += step) {
        double c = (double)((long double)k * 1.570796326794896619231321691639751442L);
        int d;
        for (d = -2; d <= 2; d++) {
            double x = d_of(bits_d(c) + (uint64_t)(int64_t)d);
            check_d(s, f, r, x);
            check_d(s, f, r, -x);
        }
    }
}

/* ---- float tests ----------------------------------------------------- */

static void test_expf(void **state)
{
    stat *s = new_stat("expf");
    (void)state;
    sweep_f(s, gr_expf, exp, 0.0f, 88.72f, 300000);
    sweep_f(s, gr_expf, exp, -0.0f, -103.9f, 300000);
    sweep_f(s, gr_expf, exp, -1e-3f, 1e-3f, 0 + 1);
    report(s, BOUND_F);
    assert_true(gr_expf(0.0f) == 1.0f);
    assert_true(gr_expf(-0.0f) == 1.0f);
    assert_true(isinf(gr_expf(89.0f)) && gr_expf(89.0f) > 0.0f);
    assert_true(isinf(gr_expf(INFINITY)));
    assert_true(gr_expf(-INFINITY) == 0.0f);
    assert_true(gr_expf(-200.0f) == 0.0f);
    assert_true(isnan(gr_expf(NAN)));
    assert_true(gr_expf(88.7f) < INFINITY);
    assert_true(gr_expf(-103.0f) > 0.0f);
}

static void test_logf(void **state)
{
    stat *s = new_stat("logf");
    (void)state;
    sweep_f(s, gr_logf, log, f_of(1u), FLT_MAX, 600000);
    sweep_f(s, gr_logf, log, 0.99f, 1.01f, 200000);
    report(s, BOUND_F);
    assert_true(isinf(gr_logf(0.0f)) && gr_logf(0.0f) < 0.0f);
    assert_true(isinf(gr_logf(-0.0f)) && gr_logf(-0.0f) < 0.0f);
    assert_true(isnan(gr_logf(-1.0f)));
    assert_true(isnan(gr_logf(-INFINITY)));
    assert_true(isnan(gr_logf(NAN)));
    assert_true(isinf(gr_logf(INFINITY)) && gr_logf(INFINITY) > 0.0f);
    assert_true(gr_logf(1.0f) == 0.0f);
}

static double pow_ref(double x, double y) { return pow(x, y); }

static void test_powf(void **state)
{
    stat *s = new_stat("powf");
    long i;
    (void)state;
    for (i = 0; i < 600000; i++) {
        /* x: any positive float; y such that |y log x| spans the range */
        float x = f_of((uint32_t)(rnd() % 0x7f7fffffu) + 1u);
        double t = -104.0 + 193.0 * (double)(rnd() >> 11) * (1.0 / 9007199254740992.0);
        float y = (float)(t / log((double)x));
        if (x == 1.0f || !isfinite(y)) {
            continue;
        }
        note(s, ulp_err_f(gr_powf(x, y), pow_ref((double)x, (double)y)), (double)x, (double)y);
    }
    for (i = 0; i < 200000; i++) {
        /* x near 1, moderate to large y */
        float x = f_of(0x3f800000u + (uint32_t)(rnd() % 0x20000u) - 0x10000u);
        float y = f_of((uint32_t)(rnd() % 0x4e000000u));
        if (rnd() & 1) {
            y = -y;
        }
        note(s, ulp_err_f(gr_powf(x, y), pow_ref((double)x, (double)y)), (double)x, (double)y);
    }
    for (i = 0; i < 200000; i++) {
        /* negative x, integer y */
        float x = -f_of((uint32_t)(rnd() % 0x7f7fffffu) + 1u);
        float y = (float)((long)(rnd() % 64) - 32);
        if (y == 0.0f) {
            continue;
        }
        x = (float)(-pow(2.0, (double)(((long)(rnd() % 256) - 128)) / fabs((double)y)) * (1.0 + 0.5 * (double)(rnd() % 1000) / 1000.0));
        note(s, ulp_err_f(gr_powf(x, y), pow_ref((double)x, (double)y)), (double)x, (double)y);
    }
    report(s, BOUND_F);
    /* C99 Annex F special cases */
    assert_true(gr_powf(NAN, 0.0f) == 1.0f);
    assert_true(gr_powf(1.0f, NAN) == 1.0f);
    assert_true(isnan(gr_powf(NAN, 1.0f)));
    assert_true(isnan(gr_powf(2.0f, NAN)));
    assert_true(isnan(gr_powf(-2.0f, 0.5f)));
    assert_true(gr_powf(-2.0f, 3.0f) == -8.0f);
    assert_true(gr_powf(-2.0f, 2.0f) == 4.0f);
    assert_true(gr_powf(-1.0f, INFINITY) == 1.0f);
    assert_true(gr_powf(0.5f, INFINITY) == 0.0f);
    assert_true(isinf(gr_powf(0.5f, -INFINITY)));
    assert_true(isinf(gr_powf(2.0f, INFINITY)));
    assert_true(gr_powf(2.0f, -INFINITY) == 0.0f);
    assert_true(isinf(gr_powf(0.0f, -1.0f)) && gr_powf(0.0f, -1.0f) > 0.0f);
    assert_true(isinf(gr_powf(-0.0f, -1.0f)) && gr_powf(-0.0f, -1.0f) < 0.0f);
    assert_true(isinf(gr_powf(-0.0f, -2.0f)) && gr_powf(-0.0f, -2.0f) > 0.0f);
    assert_true(gr_powf(-0.0f, 3.0f) == 0.0f && signbit(gr_powf(-0.0f, 3.0f)));
    assert_true(gr_powf(-0.0f, 2.0f) == 0.0f && !signbit(gr_powf(-0.0f, 2.0f)));
    assert_true(gr_powf(INFINITY, -1.0f) == 0.0f);
    assert_true(isinf(gr_powf(INFINITY, 0.5f)));
    assert_true(gr_powf(-INFINITY, -3.0f) == 0.0f && signbit(gr_powf(-INFINITY, -3.0f)));
    assert_true(isinf(gr_powf(-INFINITY, 3.0f)) && gr_powf(-INFINITY, 3.0f) < 0.0f);
    assert_true(isinf(gr_powf(-INFINITY, 2.0f)) && gr_powf(-INFINITY, 2.0f) > 0.0f);
    assert_true(isinf(gr_powf(10.0f, 40.0f)));
    assert_true(gr_powf(10.0f, -50.0f) == 0.0f);
    assert_true(gr_powf(2.0f, -149.0f) == f_of(1u));
    assert_true(gr_powf(2.0f, 10.0f) == 1024.0f);
    assert_true(gr_powf(4.0f, 0.5f) == 2.0f);
}

static void trig_sweeps_f(stat *s, fn_f f, ref_f r)
{
    sweep_f(s, f, r, 0.0f, 1e5f, 500000);
    sweep_f(s, f, r, -0.0f, -1e5f, 150000);
    sweep_f(s, f, r, 1e5f, FLT_MAX, 100000);
    near_pio2_f(s, f, r, 20000);
}

static void test_sinf(void **state)
{
    stat *s = new_stat("sinf");
    (void)state;
    trig_sweeps_f(s, gr_sinf, sin);
    report(s, BOUND_F);
    assert_true(gr_sinf(0.0f) == 0.0f && !signbit(gr_sinf(0.0f)));
    assert_true(gr_sinf(-0.0f) == 0.0f && signbit(gr_sinf(-0.0f)));
    assert_true(isnan(gr_sinf(INFINITY)) && isnan(gr_sinf(-INFINITY)) && isnan(gr_sinf(NAN)));
}

static void test_cosf(void **state)
{
    stat *s = new_stat("cosf");
    (void)state;
    trig_sweeps_f(s, gr_cosf, cos);
    report(s, BOUND_F);
    assert_true(gr_cosf(0.0f) == 1.0f && gr_cosf(-0.0f) == 1.0f);
    assert_true(isnan(gr_cosf(INFINITY)) && isnan(gr_cosf(NAN)));
}

static void test_tanf(void **state)
{
    stat *s = new_stat("tanf");
    (void)state;
    trig_sweeps_f(s, gr_tanf, tan);
    report(s, BOUND_F);
    assert_true(signbit(gr_tanf(-0.0f)) && gr_tanf(-0.0f) == 0.0f);
    assert_true(isnan(gr_tanf(INFINITY)) && isnan(gr_tanf(NAN)));
}

static void test_atanf(void **state)
{
    stat *s = new_stat("atanf");
    (void)state;
    sweep_f(s, gr_atanf, atan, 0.0f, INFINITY, 500000);
    sweep_f(s, gr_atanf, atan, -0.0f, -INFINITY, 200000);
    sweep_f(s, gr_atanf, atan, 0.0f, 4.0f, 300000);
    {
        /* the table boundaries (2k+1)/16, where k = round(8u) changes */
        int k;
        for (k = 0; k < 8; k++) {
            float b = (float)(2 * k + 1) / 16.0f;
            sweep_f(s, gr_atanf, atan, b * 0.9999f, b * 1.0001f, 4000);
            sweep_f(s, gr_atanf, atan, 1.0f / (b * 0.9999f), 1.0f / (b * 1.0001f), 4000);
        }
    }
    report(s, BOUND_F);
    assert_true(signbit(gr_atanf(-0.0f)));
    assert_true(gr_atanf(INFINITY) == (float)(GR_PI / 2.0));
    assert_true(gr_atanf(-INFINITY) == -(float)(GR_PI / 2.0));
    assert_true(isnan(gr_atanf(NAN)));
}

static float atan2_y;
static float atan2f_of_x(float x) { return gr_atan2f(atan2_y, x); }

static void test_atan2f(void **state)
{
    stat *s = new_stat("atan2f");
    long i;
    const float pi = (float)GR_PI, pio2 = (float)(GR_PI / 2.0);
    (void)state;
    (void)atan2f_of_x;
    for (i = 0; i < 1000000; i++) {
        float y = f_of((uint32_t)rnd());
        float x = f_of((uint32_t)rnd());
        if (i & 1) {
            /* similar magnitudes: the interesting region */
            x = f_of((bits_f(y) & 0x80000000u) ^ (uint32_t)(rnd() & 0x80000000u)
                     ^ ((bits_f(y) & 0x7fffffffu) + (uint32_t)(rnd() % 0x4000000u) - 0x2000000u));
        }
        if (isnan(x) || isnan(y)) {
            continue;
        }
        note(s, ulp_err_f(gr_atan2f(y, x), atan2((double)y, (double)x)), (double)y, (double)x);
    }
    report(s, BOUND_F);
    assert_true(gr_atan2f(0.0f, 0.0f) == 0.0f && !signbit(gr_atan2f(0.0f, 0.0f)));
    assert_true(gr_atan2f(-0.0f, 0.0f) == 0.0f && signbit(gr_atan2f(-0.0f, 0.0f)));
    assert_true(gr_atan2f(0.0f, -0.0f) == pi);
    assert_true(gr_atan2f(-0.0f, -0.0f) == -pi);
    assert_true(gr_atan2f(0.0f, -1.0f) == pi && gr_atan2f(-0.0f, -1.0f) == -pi);
    assert_true(gr_atan2f(1.0f, 0.0f) == pio2 && gr_atan2f(-1.0f, -0.0f) == -pio2);
    assert_true(gr_atan2f(1.0f, -INFINITY) == pi && gr_atan2f(-1.0f, INFINITY) == -0.0f);
    assert_true(gr_atan2f(INFINITY, 3.0f) == pio2);
    assert_true(gr_atan2f(INFINITY, INFINITY) == (float)(GR_PI / 4.0));
    assert_true(gr_atan2f(-INFINITY, -INFINITY) == -(float)(3.0 * GR_PI / 4.0));
    assert_true(gr_atan2f(1.0f, 1.0f) == (float)(GR_PI / 4.0));
    assert_true(isnan(gr_atan2f(NAN, 1.0f)) && isnan(gr_atan2f(1.0f, NAN)));
}

static void test_asinf_acosf(void **state)
{
    stat *s = new_stat("asinf");
    stat *c = new_stat("acosf");
    (void)state;
    sweep_f(s, gr_asinf, asin, 0.0f, 1.0f, 400000);
    sweep_f(s, gr_asinf, asin, -0.0f, -1.0f, 200000);
    sweep_f(s, gr_asinf, asin, 0.4f, 1.0f, 200000);
    sweep_f(c, gr_acosf, acos, 0.0f, 1.0f, 400000);
    sweep_f(c, gr_acosf, acos, -0.0f, -1.0f, 200000);
    sweep_f(c, gr_acosf, acos, 0.4f, 1.0f, 200000);
    sweep_f(c, gr_acosf, acos, -0.4f, -1.0f, 200000);
    report(s, BOUND_F);
    report(c, BOUND_F);
    assert_true(signbit(gr_asinf(-0.0f)));
    assert_true(gr_asinf(1.0f) == (float)(GR_PI / 2.0) && gr_asinf(-1.0f) == -(float)(GR_PI / 2.0));
    assert_true(gr_acosf(1.0f) == 0.0f && gr_acosf(-1.0f) == (float)GR_PI);
    assert_true(isnan(gr_asinf(1.0000001f)) && isnan(gr_acosf(-1.0000001f)));
    assert_true(isnan(gr_asinf(NAN)) && isnan(gr_acosf(NAN)) && isnan(gr_asinf(INFINITY)));
}

/* ---- double tests -------------------------------------------------------- */

#define ND 120000

static void test_exp(void **state)
{
    stat *s = new_stat("exp");
    (void)state;
    sweep_d(s, gr_exp, expl, 0.0, 709.78, ND);
    sweep_d(s, gr_exp, expl, -0.0, -745.1, ND);
    report(s, REF_IS_EXACT ? BOUND_D : 2.0);
    assert_true(gr_exp(0.0) == 1.0);
    assert_true(isinf(gr_exp(710.0)) && isinf(gr_exp(D_INF)));
    assert_true(gr_exp(-746.0) == 0.0 && gr_exp(-D_INF) == 0.0);
    assert_true(gr_exp(-745.0) > 0.0);
    assert_true(isnan(gr_exp(D_NAN)));
}

static void test_log(void **state)
{
    stat *s = new_stat("log");
    (void)state;
    sweep_d(s, gr_log, logl, d_of(1u), DBL_MAX, 2 * ND);
    sweep_d(s, gr_log, logl, 0.999, 1.001, ND);
    report(s, REF_IS_EXACT ? BOUND_D : 2.0);
    assert_true(isinf(gr_log(0.0)) && gr_log(-0.0) < 0.0);
    assert_true(isnan(gr_log(-1.0)) && isnan(gr_log(D_NAN)));
    assert_true(isinf(gr_log(D_INF)));
    assert_true(gr_log(1.0) == 0.0);
}

static void test_pow(void **state)
{
    stat *s = new_stat("pow");
    long i;
    (void)state;
    for (i = 0; i < 2 * ND; i++) {
        double x = d_of((rnd() % 0x7fefffffffffffffull) + 1u);
        double t = -745.0 + 1454.0 * (double)(rnd() >> 11) * (1.0 / 9007199254740992.0);
        double y = t / (double)logl((long double)x);
        if (x == 1.0 || !isfinite(y)) {
            continue;
        }
        note(s, ulp_err_d(gr_pow(x, y), powl((long double)x, (long double)y)), x, y);
    }
    for (i = 0; i < ND / 2; i++) {
        double x = d_of(0x3ff0000000000000ull + (rnd() % 0x2000000000ull) - 0x1000000000ull);
        double y = d_of(rnd() % 0x43e0000000000000ull);
        if (rnd() & 1) {
            y = -y;
        }
        note(s, ulp_err_d(gr_pow(x, y), powl((long double)x, (long double)y)), x, y);
    }
    report(s, REF_IS_EXACT ? BOUND_D : 2.0);
    assert_true(gr_pow(D_NAN, 0.0) == 1.0 && gr_pow(1.0, D_NAN) == 1.0);
    assert_true(isnan(gr_pow(-2.0, 0.5)) && isnan(gr_pow(D_NAN, 2.0)));
    assert_true(gr_pow(-2.0, 3.0) == -8.0 && gr_pow(-2.0, -2.0) == 0.25);
    assert_true(gr_pow(-1.0, -D_INF) == 1.0);
    assert_true(isinf(gr_pow(0.0, -3.0)) && isinf(gr_pow(-0.0, -3.0)) && gr_pow(-0.0, -3.0) < 0.0);
    assert_true(gr_pow(-0.0, 0.5) == 0.0 && !signbit(gr_pow(-0.0, 0.5)));
    assert_true(isinf(gr_pow(-D_INF, 5.0)) && gr_pow(-D_INF, 5.0) < 0.0);
    assert_true(gr_pow(2.0, -1074.0) == d_of(1u));
    assert_true(gr_pow(2.0, 0.5) == sqrt(2.0));
    assert_true(isinf(gr_pow(10.0, 400.0)) && gr_pow(10.0, -400.0) == 0.0);
}

static void trig_sweeps_d(stat *s, fn_d f, ref_d r)
{
    sweep_d(s, f, r, 0.0, 1e9, ND);
    sweep_d(s, f, r, -0.0, -1e9, ND / 4);
    sweep_d(s, f, r, 1e9, DBL_MAX, ND / 4);
    near_pio2_d(s, f, r, 2000000, 97);
}

static void test_sin(void **state)
{
    stat *s = new_stat("sin");
    (void)state;
    trig_sweeps_d(s, gr_sin, sinl);
    report(s, REF_IS_EXACT ? BOUND_D : 2.0);
    assert_true(signbit(gr_sin(-0.0)) && isnan(gr_sin(D_INF)) && isnan(gr_sin(D_NAN)));
}

static void test_cos(void **state)
{
    stat *s = new_stat("cos");
    (void)state;
    trig_sweeps_d(s, gr_cos, cosl);
    report(s, REF_IS_EXACT ? BOUND_D : 2.0);
    assert_true(gr_cos(-0.0) == 1.0 && isnan(gr_cos(-D_INF)));
}

static void test_tan(void **state)
{
    stat *s = new_stat("tan");
    (void)state;
    trig_sweeps_d(s, gr_tan, tanl);
    report(s, REF_IS_EXACT ? BOUND_D : 2.0);
    assert_true(signbit(gr_tan(-0.0)) && isnan(gr_tan(D_INF)));
}

static void test_atan(void **state)
{
    stat *s = new_stat("atan");
    (void)state;
    sweep_d(s, gr_atan, atanl, 0.0, D_INF, 2 * ND);
    sweep_d(s, gr_atan, atanl, -0.0, -D_INF, ND / 2);
    sweep_d(s, gr_atan, atanl, 0.0, 4.0, ND);
    {
        int k;
        for (k = 0; k < 8; k++) {
            double b = (double)(2 * k + 1) / 16.0;
            sweep_d(s, gr_atan, atanl, b * (1.0 - 1e-12), b * (1.0 + 1e-12), 2000);
        }
    }
    report(s, REF_IS_EXACT ? BOUND_D : 2.0);
    assert_true(gr_atan(D_INF) == GR_PI / 2.0 && signbit(gr_atan(-0.0)));
}

static void test_atan2(void **state)
{
    stat *s = new_stat("atan2");
    long i;
    (void)state;
    for (i = 0; i < 3 * ND; i++) {
        double y = d_of(rnd());
        double x = d_of(rnd());
        if (i & 1) {
            x = d_of((bits_d(y) & 0x8000000000000000ull) ^ (rnd() & 0x8000000000000000ull)
                     ^ ((bits_d(y) & 0x7fffffffffffffffull) + (rnd() % 0x40000000000000ull) - 0x20000000000000ull));
        }
        if (isnan(x) || isnan(y)) {
            continue;
        }
        note(s, ulp_err_d(gr_atan2(y, x), atan2l((long double)y, (long double)x)), y, x);
    }
    report(s, REF_IS_EXACT ? BOUND_D : 2.0);
    assert_true(gr_atan2(0.0, -0.0) == GR_PI && gr_atan2(-0.0, -0.0) == -GR_PI);
    assert_true(signbit(gr_atan2(-0.0, 0.0)) && gr_atan2(-1.0, 0.0) == -GR_PI / 2.0);
    assert_true(gr_atan2(-D_INF, -D_INF) == -3.0 * GR_PI / 4.0);
    assert_true(isnan(gr_atan2(D_NAN, 0.0)));
}

static void test_asin_acos(void **state)
{
    stat *s = new_stat("asin");
    stat *c = new_stat("acos");
    (void)state;
    sweep_d(s, gr_asin, asinl, 0.0, 1.0, 2 * ND);
    sweep_d(s, gr_asin, asinl, -0.0, -1.0, ND / 2);
    sweep_d(s, gr_asin, asinl, 0.4, 1.0, ND);
    sweep_d(c, gr_acos, acosl, 0.0, 1.0, ND);
    sweep_d(c, gr_acos, acosl, -0.0, -1.0, ND);
    sweep_d(c, gr_acos, acosl, 0.4, 1.0, ND);
    sweep_d(c, gr_acos, acosl, -0.4, -1.0, ND);
    report(s, REF_IS_EXACT ? BOUND_D : 2.0);
    report(c, REF_IS_EXACT ? BOUND_D : 2.0);
    assert_true(gr_asin(1.0) == GR_PI / 2.0 && gr_acos(-1.0) == GR_PI && gr_acos(1.0) == 0.0);
    assert_true(isnan(gr_asin(1.0000000000000002)) && isnan(gr_acos(D_NAN)));
}

/* ---- exact helpers and the square roots ------------------------------------- */

static int same_f(float a, float b) { return (isnan(a) && isnan(b)) || bits_f(a) == bits_f(b); }
static int same_d(double a, double b) { return (isnan(a) && isnan(b)) || bits_d(a) == bits_d(b); }

static void test_sqrt(void **state)
{
    int64_t i, bad = 0; /* 2^32 floats: more than a 32-bit long holds */
    (void)state;
    /* every 61st float (sign included), random ones, and the specials */
    for (i = 0; i < ((int64_t)1 << 32); i += 61) {
        float x = f_of((uint32_t)i);
        if (!same_f(gr__sqrtf_soft(x), sqrtf(x)) || !same_f(gr_sqrtf(x), sqrtf(x))) {
            bad++;
        }
    }
    for (i = 0; i < 0x800000; i += 3) { /* subnormals */
        float x = f_of((uint32_t)i);
        bad += !same_f(gr__sqrtf_soft(x), sqrtf(x));
    }
    for (i = 0; i < 1000000; i++) {
        double x = d_of(rnd());
        double d = d_of(rnd() & 0x000fffffffffffffull); /* subnormal */
        bad += !same_d(gr__sqrt_soft(x), sqrt(x));
        bad += !same_d(gr__sqrt_soft(d), sqrt(d));
        bad += !same_d(gr_sqrt(x), sqrt(x));
    }
    assert_int_equal(bad, 0);
    assert_true(same_f(gr__sqrtf_soft(-0.0f), -0.0f) && same_f(gr__sqrtf_soft(0.0f), 0.0f));
    assert_true(isnan(gr__sqrtf_soft(-1.0f)) && isnan(gr__sqrtf_soft(NAN)) && isinf(gr__sqrtf_soft(INFINITY)));
    assert_true(isnan(gr__sqrtf_soft(-INFINITY)) && isnan(gr__sqrtf_soft(-f_of(1u))));
    assert_true(same_d(gr__sqrt_soft(-0.0), -0.0) && isnan(gr__sqrt_soft(-1.0)));
    assert_true(isinf(gr__sqrt_soft(D_INF)) && isnan(gr__sqrt_soft(-D_INF)));
    assert_true(gr__sqrt_soft(d_of(1u)) == sqrt(d_of(1u)) && gr__sqrt_soft(DBL_MAX) == sqrt(DBL_MAX));
    assert_true(gr__sqrtf_soft(FLT_MAX) == sqrtf(FLT_MAX) && gr__sqrtf_soft(4.0f) == 2.0f);
    print_message("  sqrt     soft and IEEE square roots agree bit for bit\n");
}

static void test_exact_helpers(void **state)
{
    long i;
    (void)state;
    for (i = 0; i < 2000000; i++) {
        float x = f_of((uint32_t)rnd());
        double d = d_of(rnd());
        if (i & 1) {
            x = (float)((double)(int64_t)(rnd() % 2000001) / 1000.0 - 1000.0);
            d = (double)(int64_t)(rnd() % 20000001) / 10000.0 - 1000.0;
        }
        assert_true(same_f(gr_floorf(x), floorf(x)));
        assert_true(same_d(gr_floor(d), floor(d)));
        assert_int_equal(gr_isfinitef(x) != 0, isfinite(x) != 0);
        assert_int_equal(gr_isfinite(d) != 0, isfinite(d) != 0);
        assert_int_equal(gr_isnanf(x) != 0, isnan(x) != 0);
    }
    assert_true(same_f(gr_floorf(-0.0f), -0.0f) && gr_floorf(-0.5f) == -1.0f && gr_floorf(0.5f) == 0.0f);
    assert_true(gr_floorf(-1.0f) == -1.0f && gr_floorf(-1.5f) == -2.0f && gr_floorf(8388607.5f) == 8388607.0f);
    assert_true(isinf(gr_floorf(-INFINITY)) && isnan(gr_floorf(NAN)));
    assert_true(same_d(gr_floor(-0.0), -0.0) && gr_floor(-0.25) == -1.0 && gr_floor(4503599627370495.5) == 4503599627370495.0);
    assert_true(!gr_isfinitef(INFINITY) && !gr_isfinitef(NAN) && gr_isfinitef(FLT_MAX) && gr_isnanf(NAN));
    assert_true(!gr_isfinite(-D_INF) && gr_isfinite(DBL_MIN) && !gr_isnanf(INFINITY));
}

static int print_table(void **state)
{
    int i;
    (void)state;
    printf("max error in ulps (float: vs double libm; double: vs long double libm%s)\n",
           REF_IS_EXACT ? "" : " - long double is double here, bounds relaxed");
    for (i = 0; i < ntable; i++) {
        printf("  %-8s %8.3f  (%ld points)\n", table[i].name, table[i].max_ulp, table[i].n);
    }
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sqrt),        cmocka_unit_test(test_exact_helpers),
        cmocka_unit_test(test_expf),        cmocka_unit_test(test_logf),
        cmocka_unit_test(test_powf),        cmocka_unit_test(test_sinf),
        cmocka_unit_test(test_cosf),        cmocka_unit_test(test_tanf),
        cmocka_unit_test(test_atanf),       cmocka_unit_test(test_atan2f),
        cmocka_unit_test(test_asinf_acosf), cmocka_unit_test(test_exp),
        cmocka_unit_test(test_log),         cmocka_unit_test(test_pow),
        cmocka_unit_test(test_sin),         cmocka_unit_test(test_cos),
        cmocka_unit_test(test_tan),         cmocka_unit_test(test_atan),
        cmocka_unit_test(test_atan2),       cmocka_unit_test(test_asin_acos),
    };
    return cmocka_run_group_tests(tests, NULL, print_table);
}
