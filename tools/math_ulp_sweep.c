/*
 * math_ulp_sweep.c - the thorough accuracy measurement behind docs/math.md
 * (the test suite samples; this sweeps). Not part of the build. From the
 * repository root:
 *
 *   make BUILD=build-math build-math/libgrotto.a
 *   cc -std=c99 -O2 -ffp-contract=off -Iinclude tools/math_ulp_sweep.c \
 *      build-math/libgrotto.a -lm -o build-math/math_ulp_sweep
 *   ./build-math/math_ulp_sweep sinf      # one function, see usage
 *   ./build-math/math_ulp_sweep hash N    # checksum of N results per function
 *
 * Float functions of one argument are swept exhaustively over every float
 * of their domain (positive half for the odd/even ones: the implementation
 * handles the sign exactly, by symmetry); the reference is the double libm
 * result. powf and the double functions use random samples (counts below);
 * the double reference is long double libm. "hash" prints an FNV-1a hash of
 * the result bits over fixed inputs, to compare architectures.
 */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grotto/core.h"

static float f_of(uint32_t u)
{
    float f;
    memcpy(&f, &u, 4);
    return f;
}
static double d_of(uint64_t u)
{
    double f;
    memcpy(&f, &u, 8);
    return f;
}
static uint32_t bits_f(float f)
{
    uint32_t u;
    memcpy(&u, &f, 4);
    return u;
}
static uint64_t bits_d(double f)
{
    uint64_t u;
    memcpy(&u, &f, 8);
    return u;
}

static uint64_t st = 987654321;
static uint64_t rnd(void)
{
    st += 0x9e3779b97f4a7c15ULL;
    return gr_hash64(st);
}

static double ulp_err_f(float got, double ref)
{
    int e;
    if (isnan(ref)) {
        return isnan(got) ? 0.0 : 1e9;
    }
    if (isinf(ref) || fabs(ref) > (double)FLT_MAX) {
        if (isinf(got) && (got > 0.0f) == (ref > 0.0)) {
            return 0.0;
        }
        ref = (ref > 0.0) ? (double)FLT_MAX : -(double)FLT_MAX;
    }
    if (isnan(got) || isinf(got)) {
        return 1e9;
    }
    frexp(ref, &e);
    return fabs((double)got - ref) / ldexp(1.0, ((e - 24) < -149) ? -149 : (e - 24));
}

static double ulp_err_d(double got, long double ref)
{
    int e;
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
    return (double)(fabsl((long double)got - ref) / ldexpl(1.0L, ((e - 53) < -1074) ? -1074 : (e - 53)));
}

typedef struct f1 {
    const char *name;
    float (*f)(float);
    double (*r)(double);
    float lo, hi; /* swept: every float in [lo, hi] (lo, hi same sign) */
    float lo2, hi2;
} f1;

typedef struct d1 {
    const char *name;
    double (*f)(double);
    long double (*r)(long double);
    double lo, hi; /* random bit patterns in [lo, hi] and [-hi, -lo] */
} d1;

static const f1 F1[] = {
    {"expf", gr_expf, exp, 0.0f, 89.0f, -0.0f, -104.0f},
    {"logf", gr_logf, log, 0.0f, INFINITY, 0.0f, 0.0f},
    {"sinf", gr_sinf, sin, 0.0f, 1e5f, 1e5f, 3.4e38f},
    {"cosf", gr_cosf, cos, 0.0f, 1e5f, 1e5f, 3.4e38f},
    {"tanf", gr_tanf, tan, 0.0f, 1e5f, 1e5f, 3.4e38f},
    {"atanf", gr_atanf, atan, 0.0f, INFINITY, 0.0f, 0.0f},
    {"asinf", gr_asinf, asin, 0.0f, 1.0f, 0.0f, 0.0f},
    {"acosf", gr_acosf, acos, 0.0f, 1.0f, -0.0f, -1.0f},
};

static const d1 D1[] = {
    {"exp", gr_exp, expl, 0.0, 745.2},
    {"log", gr_log, logl, 0.0, DBL_MAX},
    {"sin", gr_sin, sinl, 0.0, 1e9},
    {"cos", gr_cos, cosl, 0.0, 1e9},
    {"tan", gr_tan, tanl, 0.0, 1e9},
    {"sinbig", gr_sin, sinl, 1e9, DBL_MAX},
    {"cosbig", gr_cos, cosl, 1e9, DBL_MAX},
    {"tanbig", gr_tan, tanl, 1e9, DBL_MAX},
    {"atan", gr_atan, atanl, 0.0, DBL_MAX},
    {"asin", gr_asin, asinl, 0.0, 1.0},
    {"acos", gr_acos, acosl, 0.0, 1.0},
};

static void sweep_range_f(const f1 *t, float a, float b, double *mx, float *wx, unsigned long *n)
{
    uint32_t ua = bits_f(a), ub = bits_f(b), lo = (ua < ub) ? ua : ub, hi = (ua < ub) ? ub : ua, u;
    if (a == 0.0f && b == 0.0f) {
        return;
    }
    for (u = lo;; u++) {
        float x = f_of(u);
        double e = ulp_err_f(t->f(x), t->r((double)x));
        ++*n;
        if (e > *mx) {
            *mx = e;
            *wx = x;
        }
        if (u == hi) {
            break;
        }
    }
}

static int run_f1(const f1 *t)
{
    double mx = 0.0;
    float wx = 0.0f;
    unsigned long n = 0;
    sweep_range_f(t, t->lo, t->hi, &mx, &wx, &n);
    sweep_range_f(t, t->lo2, t->hi2, &mx, &wx, &n);
    printf("%-7s exhaustive %11lu floats  max %.3f ulp at x=%.9g\n", t->name, n, mx, (double)wx);
    return 0;
}

static int run_d1(const d1 *t, long n)
{
    uint64_t lo = bits_d(t->lo), hi = bits_d(t->hi);
    double mx = 0.0, wx = 0.0;
    long i;
    for (i = 0; i < n; i++) {
        double x = d_of(lo + rnd() % (hi - lo + 1u));
        double e;
        if (i & 1) {
            x = -x;
        }
        e = ulp_err_d(t->f(x), t->r((long double)x));
        if (e > mx) {
            mx = e;
            wx = x;
        }
    }
    printf("%-7s random %11ld doubles in +-[%g, %g]  max %.3f ulp at x=%.17g\n", t->name, n, t->lo, t->hi, mx, wx);
    return 0;
}

static int run_powf(long n)
{
    double mx = 0.0, wx = 0.0, wy = 0.0;
    long i;
    for (i = 0; i < n; i++) {
        float x = f_of((uint32_t)(rnd() % 0x7f7fffffu) + 1u);
        double t = -104.0 + 193.0 * (double)(rnd() >> 11) * (1.0 / 9007199254740992.0);
        float y = (float)(t / log((double)x));
        double e;
        if (i % 4 == 3) {
            x = f_of(0x3f800000u + (uint32_t)(rnd() % 0x40000u) - 0x20000u);
            y = (float)(t / log((double)x));
        }
        if (x == 1.0f || !isfinite(y)) {
            continue;
        }
        e = ulp_err_f(gr_powf(x, y), pow((double)x, (double)y));
        if (e > mx) {
            mx = e;
            wx = x;
            wy = y;
        }
    }
    printf("powf    random %11ld pairs (|y log x| <= 104)  max %.3f ulp at x=%.9g y=%.9g\n", n, mx, wx, wy);
    return 0;
}

static int run_atan2f(long n)
{
    double mx = 0.0, wx = 0.0, wy = 0.0;
    long i;
    for (i = 0; i < n; i++) {
        float y = f_of((uint32_t)rnd()), x = f_of((uint32_t)rnd());
        double e;
        if (i & 1) {
            x = f_of((bits_f(x) & 0x80000000u) | ((bits_f(y) & 0x7fffffffu) + (uint32_t)(rnd() % 0x8000000u) - 0x4000000u));
        }
        if (isnan(x) || isnan(y)) {
            continue;
        }
        e = ulp_err_f(gr_atan2f(y, x), atan2((double)y, (double)x));
        if (e > mx) {
            mx = e;
            wx = x;
            wy = y;
        }
    }
    printf("atan2f  random %11ld pairs  max %.3f ulp at y=%.9g x=%.9g\n", n, mx, wy, wx);
    return 0;
}

static int run_pow(long n)
{
    double mx = 0.0, wx = 0.0, wy = 0.0;
    long i;
    for (i = 0; i < n; i++) {
        double x = d_of((rnd() % 0x7fefffffffffffffull) + 1u);
        double t = -745.0 + 1454.0 * (double)(rnd() >> 11) * (1.0 / 9007199254740992.0), y, e;
        if (i % 4 == 3) {
            x = d_of(0x3ff0000000000000ull + (rnd() % 0x20000000000ull) - 0x10000000000ull);
        }
        y = t / (double)logl((long double)x);
        if (x == 1.0 || !isfinite(y)) {
            continue;
        }
        e = ulp_err_d(gr_pow(x, y), powl((long double)x, (long double)y));
        if (e > mx) {
            mx = e;
            wx = x;
            wy = y;
        }
    }
    printf("pow     random %11ld pairs (|y log x| <= 745)  max %.3f ulp at x=%.17g y=%.17g\n", n, mx, wx, wy);
    return 0;
}

static int run_atan2(long n)
{
    double mx = 0.0, wx = 0.0, wy = 0.0;
    long i;
    for (i = 0; i < n; i++) {
        double y = d_of(rnd()), x = d_of(rnd()), e;
        if (i & 1) {
            x = d_of((bits_d(x) & 0x8000000000000000ull)
                     | ((bits_d(y) & 0x7fffffffffffffffull) + (rnd() % 0x80000000000000ull) - 0x40000000000000ull));
        }
        if (isnan(x) || isnan(y)) {
            continue;
        }
        e = ulp_err_d(gr_atan2(y, x), atan2l((long double)y, (long double)x));
        if (e > mx) {
            mx = e;
            wx = x;
            wy = y;
        }
    }
    printf("atan2   random %11ld pairs  max %.3f ulp at y=%.17g x=%.17g\n", n, mx, wy, wx);
    return 0;
}

/* FNV-1a over the result bits of every function on n fixed inputs each */
static int run_hash(long n)
{
    uint64_t h = 1469598103934665603ULL;
    long i;
    size_t k;
#define MIX(v)                          \
    do {                                \
        h ^= (uint64_t)(v);             \
        h *= 1099511628211ULL;          \
    } while (0)
    for (k = 0; k < sizeof F1 / sizeof F1[0]; k++) {
        uint64_t hk = h;
        st = 1;
        for (i = 0; i < n; i++) {
            float x = f_of((uint32_t)rnd());
            if (i & 1) {
                x = (float)((double)(int32_t)(uint32_t)rnd() * 1e-7);
            }
            MIX(bits_f(F1[k].f(x)));
        }
        printf("%-7s %016llx\n", F1[k].name, (unsigned long long)(h ^ hk));
    }
    for (k = 0; k < sizeof D1 / sizeof D1[0]; k++) {
        uint64_t hk = h;
        st = 2;
        for (i = 0; i < n; i++) {
            double x = d_of(rnd());
            if (i & 1) {
                x = (double)(int64_t)rnd() * 1e-16;
            }
            MIX(bits_d(D1[k].f(x)));
        }
        printf("%-7s %016llx\n", D1[k].name, (unsigned long long)(h ^ hk));
    }
    {
        static const char *names[7] = {"powf", "atan2f", "atan2f2", "pow", "atan2", "sqrtf", "sqrt"};
        uint64_t g[7];
        int q;
        for (q = 0; q < 7; q++) {
            g[q] = 1469598103934665603ULL;
        }
#define GMIX(q, v)                      \
    do {                                \
        g[q] ^= (uint64_t)(v);          \
        g[q] *= 1099511628211ULL;       \
    } while (0)
        st = 3;
        for (i = 0; i < n; i++) {
            float x = f_of((uint32_t)rnd() & 0x7fffffffu), y = (float)((double)(int32_t)(uint32_t)rnd() * 1e-8);
            double xd = d_of(rnd() & 0x7fffffffffffffffull), yd = (double)(int64_t)rnd() * 1e-17;
            GMIX(0, bits_f(gr_powf(x, y)));
            GMIX(1, bits_f(gr_atan2f(y, x)));
            /* separate statements: argument evaluation order is unspecified */
            float ry = f_of((uint32_t)rnd());
            float rx = f_of((uint32_t)rnd());
            double dy, dx;
            GMIX(2, bits_f(gr_atan2f(ry, rx)));
            GMIX(3, bits_d(gr_pow(xd, yd)));
            dy = d_of(rnd());
            dx = d_of(rnd());
            GMIX(4, bits_d(gr_atan2(dy, dx)));
            GMIX(5, bits_f(gr_sqrtf(x)));
            GMIX(6, bits_d(gr_sqrt(xd)));
        }
        for (q = 0; q < 7; q++) {
            printf("%-7s %016llx\n", names[q], (unsigned long long)g[q]);
            MIX(g[q]);
        }
    }
    printf("all     %016llx\n", (unsigned long long)h);
    return 0;
}

int main(int argc, char **argv)
{
    size_t k;
    long n;
    if (argc < 2) {
        fprintf(stderr, "usage: %s NAME [N] | hash N   (NAME: expf logf sinf cosf tanf atanf asinf acosf\n"
                        "       powf atan2f exp log sin cos tan sinbig cosbig tanbig atan asin acos pow atan2)\n",
                argv[0]);
        return 2;
    }
    n = (argc > 2) ? atol(argv[2]) : 10000000L;
    if (strcmp(argv[1], "hash") == 0) {
        return run_hash(n);
    }
    for (k = 0; k < sizeof F1 / sizeof F1[0]; k++) {
        if (strcmp(argv[1], F1[k].name) == 0) {
            return run_f1(&F1[k]);
        }
    }
    for (k = 0; k < sizeof D1 / sizeof D1[0]; k++) {
        if (strcmp(argv[1], D1[k].name) == 0) {
            return run_d1(&D1[k], n);
        }
    }
    if (strcmp(argv[1], "powf") == 0) {
        return run_powf(n);
    }
    if (strcmp(argv[1], "atan2f") == 0) {
        return run_atan2f(n);
    }
    if (strcmp(argv[1], "pow") == 0) {
        return run_pow(n);
    }
    if (strcmp(argv[1], "atan2") == 0) {
        return run_atan2(n);
    }
    fprintf(stderr, "unknown function %s\n", argv[1]);
    return 2;
}
