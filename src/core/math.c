/*
 * math.c - grotto's own deterministic elementary functions (float and
 * double). None calls libm; docs/math.md lists domains and measured errors.
 *
 * Determinism. Every result is computed from IEEE 754 +, -, *, / and sqrt
 * (all correctly rounded), integer and bit operations, and int<->float
 * conversions (also exactly specified). The build uses -ffp-contract=off,
 * so no multiply-add is fused; every expression is parenthesised so the
 * evaluation order is fixed by the text; float functions use float
 * arithmetic only and double functions double only, with no long double,
 * so nothing depends on FLT_EVAL_METHOD being 0 beyond what C99 requires of
 * assignments and casts (each intermediate is stored to a named variable
 * or is an operand of one operation). NaN results are always the one quiet
 * NaN 0x7fc00000 / 0x7ff8000000000000, built from bits, so even NaN bit
 * patterns agree across architectures. Hence the same bits on gcc/clang and
 * x86-64/AArch64/ARMv7/RISC-V.
 *
 * Error-free transformations (Dekker 1971; Knuth TAOCP vol. 2, 4.2.2):
 * two_sum/fast_two_sum give a + b = s + e exactly; two_prod uses Veltkamp
 * splitting (constant 2^12+1 for float, 2^27+1 for double) to give
 * a * b = p + e exactly with no FMA. They let the float functions carry
 * about 48 bits where they need it (pow, argument reduction, atan) without
 * any double arithmetic, which the Cortex-M4F does not have.
 *
 * Algorithms (coefficients: minimax by Remez exchange, generated and
 * reproducible with tools/gen_math_coeffs.py into math_coeffs.h):
 *  - exp: Tang's table-driven method (P. T. P. Tang, "Table-driven
 *    implementation of the exponential function in IEEE floating-point
 *    arithmetic", ACM TOMS 15(2), 1989): x = (32m + j) ln2/32 + r with a
 *    two-part Cody-Waite constant (W. J. Cody, W. Waite, "Software Manual
 *    for the Elementary Functions", 1980); e^x = 2^m 2^(j/32) e^r with
 *    2^(j/32) as hi+lo and e^r = 1 + r + r^2 E(r). The double version uses
 *    128 table entries.
 *  - log: table-driven (Tang, "Table-driven implementation of the
 *    logarithm function", ACM TOMS 16(4), 1990): x = 2^e z, z in
 *    [0.701, 1.402), 128 intervals each with c ~ 1/z; r = z c - 1 computed
 *    exactly with two_prod; log x = e ln2 + log(1/c) + log1p(r) where
 *    e ln2_hi + log(1/c)_hi is exact (both on a 2^-16 / 2^-42 grid).
 *  - pow: exp(y log x) with log x carried as hi+lo and y log x formed with
 *    two_prod, so the ~2^-40 relative error of the logarithm, not its
 *    rounding, reaches the exponent.
 *  - sin/cos/tan: exact Payne-Hanek reduction (M. Payne, R. Hanek,
 *    "Radian reduction for trigonometric functions", SIGNUM Newsl. 18,
 *    1983) with integer arithmetic on the bits of 2/pi, for every finite
 *    argument; then minimax kernels on |r| <= pi/4 that take r as hi+lo.
 *    tan is sin/cos (or -cos/sin) with a correcting division step.
 *  - atan/atan2: reduction to u in [0,1] (1/x, carried as hi+lo), then
 *    atan u = atan(k/8) + atan(v), v = (u - k/8)/(1 + u k/8), |v| <= 1/16
 *    (Muller, "Elementary Functions", 3rd ed. 2016, sec. 11), table of
 *    atan(k/8) as hi+lo.
 *  - asin/acos: minimax polynomial on |x| <= 1/2; above, the identity
 *    asin x = pi/2 - 2 asin(sqrt((1-x)/2)) with the square root as hi+lo.
 *  - sqrt: the IEEE operation (GR_HW_SQRT 1) or a digit-by-digit integer
 *    square root of the significand with exact round-to-nearest (0).
 */
#include "grotto/core.h"
#include "core_int.h"
#include "math_coeffs.h"

typedef union fbits {
    float f;
    uint32_t u;
} fbits;
typedef union dbits {
    double f;
    uint64_t u;
} dbits;

static uint32_t fb(float x)
{
    fbits b;
    b.f = x;
    return b.u;
}
static float bf(uint32_t u)
{
    fbits b;
    b.u = u;
    return b.f;
}
static uint64_t db(double x)
{
    dbits b;
    b.f = x;
    return b.u;
}
static double bd(uint64_t u)
{
    dbits b;
    b.u = u;
    return b.f;
}

static float nanf_(void) { return bf(0x7fc00000u); }
static float inff_(void) { return bf(0x7f800000u); }
static double nan_(void) { return bd(0x7ff8000000000000ull); }
static double inf_(void) { return bd(0x7ff0000000000000ull); }

/* 2^m for m in [-126, 127] / [-1022, 1023], exact. */
static float pow2f(int m) { return bf((uint32_t)(m + 127) << 23); }
static double pow2d(int m) { return bd((uint64_t)(m + 1023) << 52); }

/* ---- error-free transformations ---------------------------------------- */

static void two_sum_f(float a, float b, float *s, float *e)
{
    float t = a + b;
    float bb = t - a;
    *e = (a - (t - bb)) + (b - bb);
    *s = t;
}
/* Needs a == 0 or exponent(a) >= exponent(b). */
static void fast_two_sum_f(float a, float b, float *s, float *e)
{
    float t = a + b;
    *e = b - (t - a);
    *s = t;
}
static void split_f(float a, float *hi, float *lo)
{
    float c = 4097.0f * a;
    float h = c - (c - a);
    *hi = h;
    *lo = a - h;
}
static void two_prod_f(float a, float b, float *p, float *e)
{
    float ah, al, bh, bl;
    float pp = a * b;
    split_f(a, &ah, &al);
    split_f(b, &bh, &bl);
    *e = (((ah * bh) - pp) + (ah * bl) + (al * bh)) + (al * bl);
    *p = pp;
}

static void two_sum_d(double a, double b, double *s, double *e)
{
    double t = a + b;
    double bb = t - a;
    *e = (a - (t - bb)) + (b - bb);
    *s = t;
}
static void fast_two_sum_d(double a, double b, double *s, double *e)
{
    double t = a + b;
    *e = b - (t - a);
    *s = t;
}
static void split_d(double a, double *hi, double *lo)
{
    double c = 134217729.0 * a;
    double h = c - (c - a);
    *hi = h;
    *lo = a - h;
}
static void two_prod_d(double a, double b, double *p, double *e)
{
    double ah, al, bh, bl;
    double pp = a * b;
    split_d(a, &ah, &al);
    split_d(b, &bh, &bl);
    *e = (((ah * bh) - pp) + (ah * bl) + (al * bh)) + (al * bl);
    *p = pp;
}

/* ---- exact helpers -------------------------------------------------------- */

int gr_isfinitef(float x) { return (fb(x) & 0x7f800000u) != 0x7f800000u; }
int gr_isfinite(double x) { return (db(x) & 0x7ff0000000000000ull) != 0x7ff0000000000000ull; }
float gr_inff(void) { return inff_(); }
int gr_isnanf(float x) { return (fb(x) & 0x7fffffffu) > 0x7f800000u; }

float gr_floorf(float x)
{
    uint32_t ix = fb(x);
    int e = (int)((ix >> 23) & 0xffu) - 127;
    uint32_t mask;
    if (e >= 23) {
        return x; /* integral, inf or NaN */
    }
    if (e < 0) {
        if ((ix & 0x7fffffffu) == 0) {
            return x; /* keeps the sign of zero */
        }
        return (ix >> 31) ? -1.0f : 0.0f;
    }
    mask = 0x007fffffu >> e;
    if ((ix & mask) == 0) {
        return x;
    }
    if (ix >> 31) {
        ix += 0x00800000u >> e;
    }
    return bf(ix & ~mask);
}

double gr_floor(double x)
{
    uint64_t ix = db(x);
    int e = (int)((ix >> 52) & 0x7ffu) - 1023;
    uint64_t mask;
    if (e >= 52) {
        return x;
    }
    if (e < 0) {
        if ((ix & 0x7fffffffffffffffull) == 0) {
            return x;
        }
        return (ix >> 63) ? -1.0 : 0.0;
    }
    mask = 0x000fffffffffffffull >> e;
    if ((ix & mask) == 0) {
        return x;
    }
    if (ix >> 63) {
        ix += 0x0010000000000000ull >> e;
    }
    return bd(ix & ~mask);
}

/* ---- square root ----------------------------------------------------------- */

/* Digit-by-digit (restoring) square root of the integer significand: the
 * classical pencil-and-paper method in base 2 (Muller 2016, sec. 6.1.1).
 * q = floor(sqrt(M)) and r = M - q^2 exactly; sqrt(M) > q + 1/2 iff
 * r > q (integers, and a tie is impossible), which gives round-to-nearest. */
float gr__sqrtf_soft(float x)
{
    uint32_t ix = fb(x);
    uint32_t m, xs, q = 0, r = 0;
    int e, i;
    if (ix >= 0x7f800000u) {
        if (ix == 0x80000000u || ix == 0x7f800000u) {
            return x; /* -0, +inf */
        }
        return nanf_();
    }
    if (ix == 0) {
        return x;
    }
    e = (int)(ix >> 23);
    m = ix & 0x007fffffu;
    if (e == 0) {
        int sh = __builtin_clz(m) - 8; /* subnormal: normalise */
        m <<= sh;
        e = 1 - sh;
    } else {
        m |= 0x00800000u;
    }
    e -= 127; /* x = m 2^(e-23), m in [2^23, 2^24) */
    if ((e % 2) != 0) {
        m <<= 1;
        e -= 1;
    }
    /* sqrt(x) = sqrt(m 2^23) 2^(e/2 - 23); M = m 2^23 has 48 bits, whose
     * top 32 are m << 7 and the rest zero. */
    xs = m << 7;
    for (i = 0; i < 24; i++) {
        uint32_t t;
        r = (r << 2) | (xs >> 30);
        xs <<= 2;
        t = (q << 2) | 1u;
        if (r >= t) {
            r -= t;
            q = (q << 1) | 1u;
        } else {
            q <<= 1;
        }
    }
    if (r > q) {
        q += 1u; /* a carry into the exponent field is the right result */
    }
    return bf(((uint32_t)(e / 2 + 127) << 23) + (q - 0x00800000u));
}

double gr__sqrt_soft(double x)
{
    uint64_t ix = db(x);
    uint64_t m, xs, q = 0, r = 0;
    int e, i;
    if (ix >= 0x7ff0000000000000ull) {
        if (ix == 0x8000000000000000ull || ix == 0x7ff0000000000000ull) {
            return x;
        }
        return nan_();
    }
    if (ix == 0) {
        return x;
    }
    e = (int)(ix >> 52);
    m = ix & 0x000fffffffffffffull;
    if (e == 0) {
        int sh = __builtin_clzll(m) - 11;
        m <<= sh;
        e = 1 - sh;
    } else {
        m |= 0x0010000000000000ull;
    }
    e -= 1023; /* x = m 2^(e-52), m in [2^52, 2^53) */
    if ((e % 2) != 0) {
        m <<= 1;
        e -= 1;
    }
    /* M = m 2^52 has 106 bits: the top 64 are m << 10, the rest zero. */
    xs = m << 10;
    for (i = 0; i < 53; i++) {
        uint64_t t;
        r = (r << 2) | (xs >> 62);
        xs <<= 2;
        t = (q << 2) | 1u;
        if (r >= t) {
            r -= t;
            q = (q << 1) | 1u;
        } else {
            q <<= 1;
        }
    }
    if (r > q) {
        q += 1u;
    }
    return bd(((uint64_t)(e / 2 + 1023) << 52) + (q - 0x0010000000000000ull));
}

float gr_sqrtf(float x)
{
#if GR_HW_SQRT
    return __builtin_sqrtf(x);
#else
    return gr__sqrtf_soft(x);
#endif
}

double gr_sqrt(double x)
{
#if GR_HW_SQRT
    return __builtin_sqrt(x);
#else
    return gr__sqrt_soft(x);
#endif
}

/* ---- exp ------------------------------------------------------------------- */

/* e^(hi+lo) for hi in [-104, 89], |lo| <= 2^-20 |hi| or so. Tang's method:
 * k = round(hi 32/ln2); r = hi - k ln2/32 (k L1 is exact as L1 has 11 bits
 * and |k| < 2^13; hi - k L1 is exact by Sterbenz); the result
 * 2^m (T_hi + (T_lo + T_hi p(r))) has one final rounding plus about
 * 2^-30 relative error, then the scaling by 2^m is exact unless the result
 * is subnormal (one more rounding). */
static float exp_core_f(float hi, float lo)
{
    float t = hi * INV_LN2_32F;
    int k = (int)(t + ((t < 0.0f) ? -0.5f : 0.5f));
    float kf = (float)k;
    float r = ((hi - (kf * LN2_32F_1)) - (kf * LN2_32F_2)) + lo;
    int j = (int)((unsigned)k & 31u);
    int m = (k - j) / 32;
    float p = r + ((r * r) * (EXPF_C0 + (r * EXPF_C1)));
    float th = expf_tab[j][0];
    float y = th + (expf_tab[j][1] + (th * p));
    if (m > 127) {
        return (y * 0x1p127f) * pow2f(m - 127);
    }
    if (m < -126) {
        return (y * pow2f(m + 100)) * 0x1p-100f;
    }
    return y * pow2f(m);
}

float gr_expf(float x)
{
    if (!(x < 89.0f)) {
        return (x == x) ? inff_() : nanf_();
    }
    if (!(x > -104.0f)) {
        return 0.0f;
    }
    return exp_core_f(x, 0.0f);
}

/* As exp_core_f with 128 table entries: |r| <= ln2/256, |k| < 2^18 and
 * L1 has 35 bits. hi in [-746, 710]. */
static double exp_core_d(double hi, double lo)
{
    double t = hi * INV_LN2_128;
    int k = (int)(t + ((t < 0.0) ? -0.5 : 0.5));
    double kf = (double)k;
    double r = ((hi - (kf * LN2_128_1)) - (kf * LN2_128_2)) + lo;
    int j = (int)((unsigned)k & 127u);
    int m = (k - j) / 128;
    double p = r + ((r * r) * (EXP_C0 + (r * (EXP_C1 + (r * (EXP_C2 + (r * EXP_C3)))))));
    double th = exp_tab[j][0];
    double y = th + (exp_tab[j][1] + (th * p));
    if (m > 1023) {
        return (y * 0x1p1023) * pow2d(m - 1023);
    }
    if (m < -1022) {
        return (y * pow2d(m + 200)) * 0x1p-200;
    }
    return y * pow2d(m);
}

double gr_exp(double x)
{
    if (!(x < 710.0)) {
        return (x == x) ? inf_() : nan_();
    }
    if (!(x > -746.0)) {
        return 0.0;
    }
    return exp_core_d(x, 0.0);
}

/* ---- log ------------------------------------------------------------------- */

#define LOGF_OFF 0x3f338000u
#define LOG_OFF 0x3fe6700000000000ull

/* log of the positive normal float with bits ix, times 2^ex, as hi + lo
 * (|lo| <= ulp(hi)/2), relative error about 2^-40. */
static void log_core_f(uint32_t ix, int ex, float *hi, float *lo)
{
    /* u = ix - OFF + 2^30, kept positive so the exponent is u >> 23. */
    uint32_t u = ix + (0x40000000u - LOGF_OFF);
    int i = (int)((u >> 16) & 127u);
    int e = (int)(u >> 23) - 128 + ex;
    float z = bf(ix - ((u & 0xff800000u) - 0x40000000u)); /* in [OFF, 2 OFF) */
    float c = logf_tab[i][0];
    float ph, pl, a, rh, rl, ef, A, s, t, r2, tail;
    two_prod_f(z, c, &ph, &pl);
    a = ph - 1.0f;                      /* exact (Sterbenz) */
    fast_two_sum_f(a, pl, &rh, &rl);    /* r = z c - 1 exactly */
    ef = (float)e;
    A = (ef * LN2F_HI) + logf_tab[i][1]; /* exact: both on the 2^-16 grid */
    two_sum_f(A, rh, &s, &t);
    r2 = rh * rh;
    /* log1p(rh + rl) = rh - rh^2/2 + rh^3 Q(rh) + rl (1 - rh) + O(rl^2) */
    tail = t + ((((ef * LN2F_LO) + logf_tab[i][2]) + (rl - (rl * rh)))
                + (((r2 * rh) * (LOGF_C0 + (rh * LOGF_C1))) - (0.5f * r2)));
    fast_two_sum_f(s, tail, hi, lo);
}

float gr_logf(float x)
{
    uint32_t ix = fb(x);
    int ex = 0;
    float hi, lo;
    if (ix - 0x00800000u >= 0x7f000000u) {
        /* zero, subnormal, negative, inf or NaN */
        if ((ix & 0x7fffffffu) == 0) {
            return -inff_();
        }
        if (ix == 0x7f800000u) {
            return x;
        }
        if (ix >= 0x7f800000u) {
            return nanf_(); /* NaN or negative */
        }
        ix = fb(x * 0x1p23f);
        ex = -23;
    }
    log_core_f(ix, ex, &hi, &lo);
    return hi + lo;
}

static void log_core_d(uint64_t ix, int ex, double *hi, double *lo)
{
    uint64_t u = ix + (0x4000000000000000ull - LOG_OFF);
    int i = (int)((u >> 45) & 127u);
    int e = (int)(u >> 52) - 1024 + ex;
    double z = bd(ix - ((u & 0xfff0000000000000ull) - 0x4000000000000000ull));
    double c = log_tab[i][0];
    double ph, pl, a, rh, rl, ef, A, s, t, r2, q, tail;
    two_prod_d(z, c, &ph, &pl);
    a = ph - 1.0;
    fast_two_sum_d(a, pl, &rh, &rl);
    ef = (double)e;
    A = (ef * LN2_HI) + log_tab[i][1]; /* exact: both on the 2^-42 grid */
    two_sum_d(A, rh, &s, &t);
    r2 = rh * rh;
    q = LOG_C0 + (rh * (LOG_C1 + (rh * (LOG_C2 + (rh * (LOG_C3 + (rh * LOG_C4)))))));
    tail = t + ((((ef * LN2_LO) + log_tab[i][2]) + (rl - (rl * rh))) + (((r2 * rh) * q) - (0.5 * r2)));
    fast_two_sum_d(s, tail, hi, lo);
}

double gr_log(double x)
{
    uint64_t ix = db(x);
    int ex = 0;
    double hi, lo;
    if (ix - 0x0010000000000000ull >= 0x7fe0000000000000ull) {
        if ((ix & 0x7fffffffffffffffull) == 0) {
            return -inf_();
        }
        if (ix == 0x7ff0000000000000ull) {
            return x;
        }
        if (ix >= 0x7ff0000000000000ull) {
            return nan_();
        }
        ix = db(x * 0x1p52);
        ex = -52;
    }
    log_core_d(ix, ex, &hi, &lo);
    return hi + lo;
}

/* ---- pow ------------------------------------------------------------------- */

/* 0: y is not an integer, 1: odd integer, 2: even integer (y finite or inf,
 * y != 0). */
static int int_class_f(float y)
{
    uint32_t iy = fb(y) & 0x7fffffffu;
    int e = (int)(iy >> 23) - 127;
    if (e >= 24) {
        return 2;
    }
    if (e < 0) {
        return 0;
    }
    if ((iy & (0x007fffffu >> e)) != 0) {
        return 0;
    }
    return ((iy >> (23 - e)) & 1u) ? 1 : 2;
}

static int int_class_d(double y)
{
    uint64_t iy = db(y) & 0x7fffffffffffffffull;
    int e = (int)(iy >> 52) - 1023;
    if (e >= 53) {
        return 2;
    }
    if (e < 0) {
        return 0;
    }
    if ((iy & (0x000fffffffffffffull >> e)) != 0) {
        return 0;
    }
    return ((iy >> (52 - e)) & 1u) ? 1 : 2;
}

float gr_powf(float x, float y)
{
    uint32_t ix = fb(x), iy = fb(y);
    uint32_t ax = ix & 0x7fffffffu, ay = iy & 0x7fffffffu;
    float sign = 1.0f, lh, ll, th, tl, t2, r;
    int ex = 0;
    if (ay == 0 || ix == 0x3f800000u) {
        return 1.0f; /* pow(x, +-0) = 1 and pow(1, y) = 1, even for NaN */
    }
    if (ax > 0x7f800000u || ay > 0x7f800000u) {
        return nanf_();
    }
    if (ix >> 31) {
        int c = int_class_f(y);
        if (c == 0 && ax != 0 && ax != 0x7f800000u) {
            return nanf_(); /* negative ** non-integer */
        }
        if (c == 1) {
            sign = -1.0f;
        }
    }
    if (ax == 0x3f800000u) {
        return sign; /* (-1) ** integer or +-inf */
    }
    if (ay == 0x7f800000u) {
        return ((ax < 0x3f800000u) == ((iy >> 31) != 0)) ? inff_() : 0.0f;
    }
    if (ax == 0) {
        return (iy >> 31) ? sign * inff_() : sign * 0.0f;
    }
    if (ax == 0x7f800000u) {
        return (iy >> 31) ? sign * 0.0f : sign * inff_();
    }
    if (ay >= 0x4f800000u) {
        /* |y| >= 2^32: |y log x| >= 2^32 2^-24 > 104 for every x != 1 */
        return ((ax > 0x3f800000u) == ((iy >> 31) == 0)) ? inff_() : 0.0f;
    }
    if (ax < 0x00800000u) {
        ax = fb(bf(ax) * 0x1p23f);
        ex = -23;
    }
    log_core_f(ax, ex, &lh, &ll);
    two_prod_f(y, lh, &th, &t2);
    tl = t2 + (y * ll);
    if (th > 89.0f) {
        return sign * inff_();
    }
    if (th < -104.0f) {
        return sign * 0.0f;
    }
    r = exp_core_f(th, tl);
    return sign * r;
}

double gr_pow(double x, double y)
{
    uint64_t ix = db(x), iy = db(y);
    uint64_t ax = ix & 0x7fffffffffffffffull, ay = iy & 0x7fffffffffffffffull;
    double sign = 1.0, lh, ll, th, tl, t2, r;
    int ex = 0;
    if (ay == 0 || ix == 0x3ff0000000000000ull) {
        return 1.0;
    }
    if (ax > 0x7ff0000000000000ull || ay > 0x7ff0000000000000ull) {
        return nan_();
    }
    if (ix >> 63) {
        int c = int_class_d(y);
        if (c == 0 && ax != 0 && ax != 0x7ff0000000000000ull) {
            return nan_();
        }
        if (c == 1) {
            sign = -1.0;
        }
    }
    if (ax == 0x3ff0000000000000ull) {
        return sign;
    }
    if (ay == 0x7ff0000000000000ull) {
        return ((ax < 0x3ff0000000000000ull) == ((iy >> 63) != 0)) ? inf_() : 0.0;
    }
    if (ax == 0) {
        return (iy >> 63) ? sign * inf_() : sign * 0.0;
    }
    if (ax == 0x7ff0000000000000ull) {
        return (iy >> 63) ? sign * 0.0 : sign * inf_();
    }
    if (ay >= 0x43f0000000000000ull) {
        /* |y| >= 2^64: |y log x| >= 2^64 2^-53 > 746 for every x != 1 */
        return ((ax > 0x3ff0000000000000ull) == ((iy >> 63) == 0)) ? inf_() : 0.0;
    }
    if (ax < 0x0010000000000000ull) {
        ax = db(bd(ax) * 0x1p52);
        ex = -52;
    }
    log_core_d(ax, ex, &lh, &ll);
    two_prod_d(y, lh, &th, &t2);
    tl = t2 + (y * ll);
    if (th > 710.0) {
        return sign * inf_();
    }
    if (th < -746.0) {
        return sign * 0.0;
    }
    r = exp_core_d(th, tl);
    return sign * r;
}

/* ---- trigonometric argument reduction --------------------------------------- */

/* Payne-Hanek: for |x| >= pi/4 (bits ax), x = n pi/2 + (rh + rl) exactly up
 * to about 2^-64 |r| (n returned mod 4). x = M 2^(E-23); only the bits of
 * 2/pi with weight >= 2^(-E-...) that can change x 2/pi mod 4 are used: a
 * 96-bit window starting at bit E-24 (bit j has weight 2^-j). The product
 * M * window has 94 fraction bits; the 2 bits above are n mod 4. */
static int reduce_f(uint32_t ax, float *rh, float *rl)
{
    int E = (int)(ax >> 23) - 127;
    uint64_t M = (uint64_t)((ax & 0x007fffffu) | 0x00800000u);
    int o = (E - 24) + 63; /* stream position of bit E-24 */
    int w = o >> 5, s = o & 31;
    uint64_t a = ((uint64_t)two_over_pi[w] << 32) | two_over_pi[w + 1];
    uint64_t b = ((uint64_t)two_over_pi[w + 2] << 32) | two_over_pi[w + 3];
    uint64_t top = (a << s) | ((b >> 1) >> (63 - s));
    uint64_t nxt = (b << s) >> 32;
    uint64_t lo = M * nxt;
    uint64_t mid = (M * (top & 0xffffffffu)) + (lo >> 32);
    uint64_t hi = (M * (top >> 32)) + (mid >> 32);
    uint64_t F = (hi << 34) | ((mid & 0xffffffffu) << 2) | ((lo & 0xffffffffu) >> 30);
    int n = (int)((hi >> 30) & 3u);
    int neg = 0, nz;
    float dh, dl, sc, ph, pe, t;
    if (F >> 63) {
        F = (~F) + 1u; /* fraction >= 1/2: r is negative, n + 1 */
        n += 1;
        neg = 1;
    }
    if (F == 0) {
        *rh = 0.0f;
        *rl = 0.0f;
        return n & 3;
    }
    nz = __builtin_clzll(F);
    F <<= nz;
    sc = pow2f(-24 - nz);
    dh = (float)(uint32_t)(F >> 40) * sc;
    dl = ((float)(uint32_t)((F >> 16) & 0xffffffu) * sc) * 0x1p-24f;
    two_prod_f(dh, PIO2F_HI, &ph, &pe);
    t = pe + ((dh * PIO2F_LO) + (dl * PIO2F_HI));
    fast_two_sum_f(ph, t, rh, rl);
    if (neg) {
        *rh = -*rh;
        *rl = -*rl;
    }
    return n & 3;
}

/* The same for doubles: x = M 2^(E-52), a 192-bit window from bit E-53,
 * the 245-bit product has 190 fraction bits; 128 of them are kept. */
static int reduce_d(uint64_t ax, double *rh, double *rl)
{
    int E = (int)(ax >> 52) - 1023;
    uint64_t M = (ax & 0x000fffffffffffffull) | 0x0010000000000000ull;
    int o = (E - 53) + 63;
    int w = o >> 5, s = o & 31;
    uint32_t wl[6], ml[2], p[8];
    uint64_t Fh, Fl, H, L, h53, l53;
    int i, j, n, neg = 0, nz, shift = 0;
    double dh, dl, ph, pe, t;
    for (i = 0; i < 6; i++) {
        uint64_t v = ((uint64_t)two_over_pi[w + 5 - i] << 32) | two_over_pi[w + 6 - i];
        wl[i] = (uint32_t)((v << s) >> 32); /* little-endian limbs */
    }
    ml[0] = (uint32_t)M;
    ml[1] = (uint32_t)(M >> 32);
    for (i = 0; i < 8; i++) {
        p[i] = 0;
    }
    for (i = 0; i < 2; i++) {
        uint64_t carry = 0;
        for (j = 0; j < 6; j++) {
            uint64_t tt = ((uint64_t)ml[i] * wl[j]) + p[i + j] + carry;
            p[i + j] = (uint32_t)tt;
            carry = tt >> 32;
        }
        p[i + 6] = (uint32_t)carry;
    }
    n = (int)(p[5] >> 30);
    Fh = (((((uint64_t)p[5] << 32) | p[4]) << 2) | (p[3] >> 30));
    Fl = (((((uint64_t)p[3] << 32) | p[2]) << 2) | (p[1] >> 30));
    if (Fh >> 63) {
        Fl = (~Fl) + 1u;
        Fh = (~Fh) + ((Fl == 0) ? 1u : 0u);
        n += 1;
        neg = 1;
    }
    if (Fh == 0) {
        Fh = Fl;
        Fl = 0;
        shift = 64;
        if (Fh == 0) {
            *rh = 0.0;
            *rl = 0.0;
            return n & 3;
        }
    }
    nz = __builtin_clzll(Fh);
    H = (nz == 0) ? Fh : ((Fh << nz) | (Fl >> (64 - nz)));
    L = Fl << nz;
    h53 = H >> 11;
    l53 = ((H & 0x7ffu) << 42) | (L >> 22);
    dh = (double)(int64_t)h53 * pow2d(-53 - nz - shift);
    dl = (double)(int64_t)l53 * pow2d(-106 - nz - shift);
    two_prod_d(dh, PIO2_HI, &ph, &pe);
    t = pe + ((dh * PIO2_LO) + (dl * PIO2_HI));
    fast_two_sum_d(ph, t, rh, rl);
    if (neg) {
        *rh = -*rh;
        *rl = -*rl;
    }
    return n & 3;
}

/* x = n pi/2 + rh + rl, |rh + rl| <= pi/4 (a hair more after rounding).
 * Returns n mod 4. ax: |x| bits, finite. */
static int rem_pio2_f(float x, float *rh, float *rl)
{
    uint32_t ix = fb(x);
    uint32_t ax = ix & 0x7fffffffu;
    int n;
    if (ax <= 0x3f490fdau) { /* |x| <= pi/4 */
        *rh = x;
        *rl = 0.0f;
        return 0;
    }
    n = reduce_f(ax, rh, rl);
    if (ix >> 31) {
        *rh = -*rh;
        *rl = -*rl;
        n = (4 - n) & 3;
    }
    return n;
}

static int rem_pio2_d(double x, double *rh, double *rl)
{
    uint64_t ix = db(x);
    uint64_t ax = ix & 0x7fffffffffffffffull;
    int n;
    if (ax <= 0x3fe921fb54442d18ull) {
        *rh = x;
        *rl = 0.0;
        return 0;
    }
    n = reduce_d(ax, rh, rl);
    if (ix >> 63) {
        *rh = -*rh;
        *rl = -*rl;
        n = (4 - n) & 3;
    }
    return n;
}

/* ---- sin / cos / tan kernels on |r| <= pi/4, r = r + rl ----------------- */

/* sin(r + rl) = r + (r^3 S(r^2) + rl cos r): returns the part after r.
 * z + zl = r^2 (zl = 0 when the rounding of r^2 is acceptable). */
static float ksin_lo_f(float r, float rl, float z, float zl)
{
    float p = SINF_C0 + (z * (SINF_C1 + (z * (SINF_C2 + (z * SINF_C3)))));
    return (((r * z) * p) + ((r * zl) * SINF_C0)) + (rl * (1.0f - (0.5f * z)));
}
/* cos(r + rl) = w + lo with w = 1 - z/2 rounded and lo its exact error
 * 1 - w - z/2 (computed exactly, the classical trick) plus the rest. */
static float kcos_f(float r, float rl, float z, float zl, float *lo)
{
    float hz = 0.5f * z;
    float w = 1.0f - hz;
    float p = COSF_C0 + (z * (COSF_C1 + (z * COSF_C2)));
    *lo = ((((1.0f - w) - hz) - (0.5f * zl)) + ((z * z) * p)) - (r * rl);
    return w;
}

float gr_sinf(float x)
{
    uint32_t ax = fb(x) & 0x7fffffffu;
    float rh, rl, c, cl, s;
    int n;
    if (ax < 0x39800000u) {
        return x; /* |x| < 2^-12: sin x = x to float precision (and -0) */
    }
    if (ax >= 0x7f800000u) {
        return nanf_();
    }
    n = rem_pio2_f(x, &rh, &rl);
    if (n & 1) {
        c = kcos_f(rh, rl, rh * rh, 0.0f, &cl);
        s = c + cl;
    } else {
        s = rh + ksin_lo_f(rh, rl, rh * rh, 0.0f);
    }
    return (n & 2) ? -s : s;
}

float gr_cosf(float x)
{
    uint32_t ax = fb(x) & 0x7fffffffu;
    float rh, rl, c, cl, s;
    int n;
    if (ax < 0x39800000u) {
        return 1.0f;
    }
    if (ax >= 0x7f800000u) {
        return nanf_();
    }
    n = rem_pio2_f(x, &rh, &rl);
    if (n & 1) {
        s = rh + ksin_lo_f(rh, rl, rh * rh, 0.0f);
    } else {
        c = kcos_f(rh, rl, rh * rh, 0.0f, &cl);
        s = c + cl;
    }
    return ((n + 1) & 2) ? -s : s;
}

/* (nh + nl) / (dh + dl) with a correcting step: q0 = nh/dh, then the
 * residual nh - q0 dh is formed exactly with two_prod. */
static float div2_f(float nh, float nl, float dh, float dl)
{
    float q0 = nh / dh;
    float ph, pl, res;
    two_prod_f(q0, dh, &ph, &pl);
    res = (((nh - ph) - pl) + nl) - (q0 * dl);
    return q0 + (res / dh);
}

float gr_tanf(float x)
{
    uint32_t ax = fb(x) & 0x7fffffffu;
    float rh, rl, sh, sl, c, cl, z, zl;
    int n;
    if (ax < 0x39800000u) {
        return x;
    }
    if (ax >= 0x7f800000u) {
        return nanf_();
    }
    n = rem_pio2_f(x, &rh, &rl);
    /* tan is a quotient of both kernels, so r^2 is formed exactly here to
     * keep each of them within about 0.1 ulp */
    two_prod_f(rh, rh, &z, &zl);
    sl = ksin_lo_f(rh, rl, z, zl);
    c = kcos_f(rh, rl, z, zl, &cl);
    /* renormalise: the sine's tail is about r^3/6, not below an ulp */
    fast_two_sum_f(rh, sl, &sh, &sl);
    fast_two_sum_f(c, cl, &c, &cl);
    if (n & 1) {
        return -div2_f(c, cl, sh, sl);
    }
    return div2_f(sh, sl, c, cl);
}

static double ksin_lo_d(double r, double rl)
{
    double z = r * r;
    double p = SIN_C0 + (z * (SIN_C1 + (z * (SIN_C2 + (z * (SIN_C3 + (z * (SIN_C4 + (z * (SIN_C5 + (z * SIN_C6)))))))))));
    return ((r * z) * p) + (rl * (1.0 - (0.5 * z)));
}
static double kcos_d(double r, double rl, double *lo)
{
    double z = r * r;
    double hz = 0.5 * z;
    double w = 1.0 - hz;
    double p = COS_C0 + (z * (COS_C1 + (z * (COS_C2 + (z * (COS_C3 + (z * (COS_C4 + (z * COS_C5)))))))));
    *lo = (((1.0 - w) - hz) + ((z * z) * p)) - (r * rl);
    return w;
}

double gr_sin(double x)
{
    uint64_t ax = db(x) & 0x7fffffffffffffffull;
    double rh, rl, c, cl, s;
    int n;
    if (ax < 0x3e40000000000000ull) {
        return x; /* |x| < 2^-27 */
    }
    if (ax >= 0x7ff0000000000000ull) {
        return nan_();
    }
    n = rem_pio2_d(x, &rh, &rl);
    if (n & 1) {
        c = kcos_d(rh, rl, &cl);
        s = c + cl;
    } else {
        s = rh + ksin_lo_d(rh, rl);
    }
    return (n & 2) ? -s : s;
}

double gr_cos(double x)
{
    uint64_t ax = db(x) & 0x7fffffffffffffffull;
    double rh, rl, c, cl, s;
    int n;
    if (ax < 0x3e40000000000000ull) {
        return 1.0;
    }
    if (ax >= 0x7ff0000000000000ull) {
        return nan_();
    }
    n = rem_pio2_d(x, &rh, &rl);
    if (n & 1) {
        s = rh + ksin_lo_d(rh, rl);
    } else {
        c = kcos_d(rh, rl, &cl);
        s = c + cl;
    }
    return ((n + 1) & 2) ? -s : s;
}

static double div2_d(double nh, double nl, double dh, double dl)
{
    double q0 = nh / dh;
    double ph, pl, res;
    two_prod_d(q0, dh, &ph, &pl);
    res = (((nh - ph) - pl) + nl) - (q0 * dl);
    return q0 + (res / dh);
}

double gr_tan(double x)
{
    uint64_t ax = db(x) & 0x7fffffffffffffffull;
    double rh, rl, sh, sl, c, cl;
    int n;
    if (ax < 0x3e40000000000000ull) {
        return x;
    }
    if (ax >= 0x7ff0000000000000ull) {
        return nan_();
    }
    n = rem_pio2_d(x, &rh, &rl);
    sl = ksin_lo_d(rh, rl);
    c = kcos_d(rh, rl, &cl);
    fast_two_sum_d(rh, sl, &sh, &sl);
    fast_two_sum_d(c, cl, &c, &cl);
    if (n & 1) {
        return -div2_d(c, cl, sh, sl);
    }
    return div2_d(sh, sl, c, cl);
}

/* ---- atan / atan2 -------------------------------------------------------------- */

/* atan(uh + ul) for u in [0, 1] as *h + *l. k = round(8u), c = k/8,
 * v = (u - c)/(1 + u c) with u - c exact and 1 + u c carried as hi+lo. */
static void katan_f(float uh, float ul, float *h, float *l)
{
    /* k = round(8u) computed exactly (8u + 0.5 could round up just below
     * u = 1/16, and then u - c would not be exact) */
    float t8 = uh * 8.0f;
    int k = (int)t8 + (((t8 - (float)(int)t8) >= 0.5f) ? 1 : 0);
    float c = (float)k * 0.125f;
    float nh = uh - c; /* exact: c is on u's grid and |u - c| <= 1/16 <= u */
    float nl = ul;
    float ph, pl, dh, dl, e, v, vl, z, s, t;
    two_prod_f(uh, c, &ph, &pl);
    fast_two_sum_f(1.0f, ph, &dh, &e);
    dl = (e + pl) + (ul * c);
    v = nh / dh;
    two_prod_f(v, dh, &ph, &pl);
    vl = ((((nh - ph) - pl) + nl) - (v * dl)) / dh;
    z = v * v;
    two_sum_f(atanf_tab[k][0], v, &s, &t);
    *h = s;
    *l = t + (atanf_tab[k][1] + (((v * z) * (ATANF_C0 + (z * (ATANF_C1 + (z * ATANF_C2))))) + (vl * (1.0f - z))));
}

/* (ah + al) - (bh + bl) */
static float sub2_f(float ah, float al, float bh, float bl, float *lo)
{
    float s, e;
    two_sum_f(ah, -bh, &s, &e);
    *lo = e + (al - bl);
    return s;
}

float gr_atanf(float x)
{
    uint32_t ix = fb(x);
    uint32_t ax = ix & 0x7fffffffu;
    float a = bf(ax), h, l, r;
    if (ax > 0x7f800000u) {
        return nanf_();
    }
    if (ax < 0x39800000u) {
        return x; /* |x| < 2^-12 */
    }
    if (ax >= 0x4c800000u) {
        r = PIO2F_HI; /* |x| >= 2^26: pi/2 - 1/x rounds to pi/2 */
    } else if (ax > 0x3f800000u) {
        float uh = 1.0f / a, ph, pl, ul;
        two_prod_f(uh, a, &ph, &pl);
        ul = ((1.0f - ph) - pl) / a;
        katan_f(uh, ul, &h, &l);
        h = sub2_f(PIO2F_HI, PIO2F_LO, h, l, &l);
        r = h + l;
    } else {
        katan_f(a, 0.0f, &h, &l);
        r = h + l;
    }
    return (ix >> 31) ? -r : r;
}

float gr_atan2f(float y, float x)
{
    uint32_t iy = fb(y), ix = fb(x);
    uint32_t ay = iy & 0x7fffffffu, ax = ix & 0x7fffffffu;
    float num, den, uh, ul, h, l, r;
    int swap;
    if (ax > 0x7f800000u || ay > 0x7f800000u) {
        return nanf_();
    }
    if (ax == 0x7f800000u || ay == 0x7f800000u) {
        /* inf/inf is pi/4 (or 3pi/4); a finite over inf is 0 or pi. */
        num = (ay == 0x7f800000u) ? 1.0f : 0.0f;
        den = (ax == 0x7f800000u) ? 1.0f : 0.0f;
    } else {
        num = bf(ay);
        den = bf(ax);
    }
    swap = num > den;
    if (swap) {
        float t = num;
        num = den;
        den = t;
    }
    /* now 0 <= num <= den. uh is the correctly rounded quotient; below
     * 2^-30 atan u = u to float precision and the tail is not needed.
     * Otherwise both are scaled by a power of 2 to den in [1, 2), so that
     * two_prod(uh, den) is exact (no overflow in the split, no underflow
     * of the error term since num >= 2^-30 den). */
    uh = (num == 0.0f) ? 0.0f : (num / den);
    ul = 0.0f;
    if (uh >= 0x1p-30f) {
        float ph, pl, sc;
        if (den >= 0x1p64f) {
            num *= 0x1p-64f;
            den *= 0x1p-64f;
        } else if (den < 0x1p-64f) {
            num *= 0x1p64f;
            den *= 0x1p64f;
        }
        sc = pow2f(127 - (int)(fb(den) >> 23));
        num *= sc;
        den *= sc;
        two_prod_f(uh, den, &ph, &pl);
        ul = ((num - ph) - pl) / den;
    }
    katan_f(uh, ul, &h, &l);
    if (swap) {
        h = sub2_f(PIO2F_HI, PIO2F_LO, h, l, &l);
    }
    if (ix >> 31) {
        h = sub2_f(PIF_HI, PIF_LO, h, l, &l);
    }
    r = h + l;
    return (iy >> 31) ? -r : r;
}

static void katan_d(double uh, double ul, double *h, double *l)
{
    double t8 = uh * 8.0;
    int k = (int)t8 + (((t8 - (double)(int)t8) >= 0.5) ? 1 : 0);
    double c = (double)k * 0.125;
    double nh = uh - c;
    double nl = ul;
    double ph, pl, dh, dl, e, v, vl, z, s, t, p;
    two_prod_d(uh, c, &ph, &pl);
    fast_two_sum_d(1.0, ph, &dh, &e);
    dl = (e + pl) + (ul * c);
    v = nh / dh;
    two_prod_d(v, dh, &ph, &pl);
    vl = ((((nh - ph) - pl) + nl) - (v * dl)) / dh;
    z = v * v;
    p = ATAN_C0 + (z * (ATAN_C1 + (z * (ATAN_C2 + (z * (ATAN_C3 + (z * (ATAN_C4 + (z * ATAN_C5)))))))));
    two_sum_d(atan_tab[k][0], v, &s, &t);
    *h = s;
    *l = t + (atan_tab[k][1] + (((v * z) * p) + (vl * (1.0 - z))));
}

static double sub2_d(double ah, double al, double bh, double bl, double *lo)
{
    double s, e;
    two_sum_d(ah, -bh, &s, &e);
    *lo = e + (al - bl);
    return s;
}

double gr_atan(double x)
{
    uint64_t ix = db(x);
    uint64_t ax = ix & 0x7fffffffffffffffull;
    double a = bd(ax), h, l, r;
    if (ax > 0x7ff0000000000000ull) {
        return nan_();
    }
    if (ax < 0x3e40000000000000ull) {
        return x; /* |x| < 2^-27 */
    }
    if (ax >= 0x4380000000000000ull) {
        r = PIO2_HI; /* |x| >= 2^57 */
    } else if (ax > 0x3ff0000000000000ull) {
        double uh = 1.0 / a, ph, pl, ul;
        two_prod_d(uh, a, &ph, &pl);
        ul = ((1.0 - ph) - pl) / a;
        katan_d(uh, ul, &h, &l);
        h = sub2_d(PIO2_HI, PIO2_LO, h, l, &l);
        r = h + l;
    } else {
        katan_d(a, 0.0, &h, &l);
        r = h + l;
    }
    return (ix >> 63) ? -r : r;
}

double gr_atan2(double y, double x)
{
    uint64_t iy = db(y), ix = db(x);
    uint64_t ay = iy & 0x7fffffffffffffffull, ax = ix & 0x7fffffffffffffffull;
    double num, den, uh, ul, h, l, r;
    int swap;
    if (ax > 0x7ff0000000000000ull || ay > 0x7ff0000000000000ull) {
        return nan_();
    }
    if (ax == 0x7ff0000000000000ull || ay == 0x7ff0000000000000ull) {
        num = (ay == 0x7ff0000000000000ull) ? 1.0 : 0.0;
        den = (ax == 0x7ff0000000000000ull) ? 1.0 : 0.0;
    } else {
        num = bd(ay);
        den = bd(ax);
    }
    swap = num > den;
    if (swap) {
        double t = num;
        num = den;
        den = t;
    }
    uh = (num == 0.0) ? 0.0 : (num / den);
    ul = 0.0;
    if (uh >= 0x1p-60) {
        double ph, pl, sc;
        if (den >= 0x1p512) {
            num *= 0x1p-512;
            den *= 0x1p-512;
        } else if (den < 0x1p-512) {
            num *= 0x1p512;
            den *= 0x1p512;
        }
        sc = pow2d(1023 - (int)(db(den) >> 52));
        num *= sc;
        den *= sc;
        two_prod_d(uh, den, &ph, &pl);
        ul = ((num - ph) - pl) / den;
    }
    katan_d(uh, ul, &h, &l);
    if (swap) {
        h = sub2_d(PIO2_HI, PIO2_LO, h, l, &l);
    }
    if (ix >> 63) {
        h = sub2_d(PI_HI, PI_LO, h, l, &l);
    }
    r = h + l;
    return (iy >> 63) ? -r : r;
}

/* ---- asin / acos ------------------------------------------------------------- */

static float pasin_f(float z)
{
    return ASINF_C0 + (z * (ASINF_C1 + (z * (ASINF_C2 + (z * (ASINF_C3 + (z * (ASINF_C4 + (z * ASINF_C5)))))))));
}

/* asin(s) for s = sqrt((1-a)/2), a in (1/2, 1], as *h + *l. */
static void asin_half_f(float a, float *h, float *l)
{
    float w = (1.0f - a) * 0.5f; /* exact */
    float sh = gr_sqrtf(w), sl = 0.0f, z;
    if (w != 0.0f) {
        float ph, pl;
        two_prod_f(sh, sh, &ph, &pl);
        sl = ((w - ph) - pl) / (2.0f * sh);
    }
    z = sh * sh;
    *h = sh;
    *l = sl + ((sh * z) * pasin_f(z));
}

float gr_asinf(float x)
{
    uint32_t ix = fb(x);
    uint32_t ax = ix & 0x7fffffffu;
    float a = bf(ax), h, l, r;
    if (ax > 0x3f800000u) {
        return nanf_(); /* |x| > 1 or NaN */
    }
    if (ax < 0x39800000u) {
        return x;
    }
    if (ax <= 0x3f000000u) {
        float z = x * x;
        return x + ((x * z) * pasin_f(z));
    }
    asin_half_f(a, &h, &l);
    h = sub2_f(PIO2F_HI, PIO2F_LO, 2.0f * h, 2.0f * l, &l);
    r = h + l;
    return (ix >> 31) ? -r : r;
}

float gr_acosf(float x)
{
    uint32_t ix = fb(x);
    uint32_t ax = ix & 0x7fffffffu;
    float a = bf(ax), h, l;
    if (ax > 0x3f800000u) {
        return nanf_();
    }
    if (ax <= 0x3f000000u) {
        float z = x * x;
        h = sub2_f(PIO2F_HI, PIO2F_LO, x, (x * z) * pasin_f(z), &l);
        return h + l;
    }
    asin_half_f(a, &h, &l);
    if (ix >> 31) {
        h = sub2_f(PIF_HI, PIF_LO, 2.0f * h, 2.0f * l, &l);
        return h + l;
    }
    return (2.0f * h) + (2.0f * l);
}

static double pasin_d(double z)
{
    double p = ASIN_C16;
    p = ASIN_C15 + (z * p);
    p = ASIN_C14 + (z * p);
    p = ASIN_C13 + (z * p);
    p = ASIN_C12 + (z * p);
    p = ASIN_C11 + (z * p);
    p = ASIN_C10 + (z * p);
    p = ASIN_C9 + (z * p);
    p = ASIN_C8 + (z * p);
    p = ASIN_C7 + (z * p);
    p = ASIN_C6 + (z * p);
    p = ASIN_C5 + (z * p);
    p = ASIN_C4 + (z * p);
    p = ASIN_C3 + (z * p);
    p = ASIN_C2 + (z * p);
    p = ASIN_C1 + (z * p);
    return ASIN_C0 + (z * p);
}

static void asin_half_d(double a, double *h, double *l)
{
    double w = (1.0 - a) * 0.5;
    double sh = gr_sqrt(w), sl = 0.0, z;
    if (w != 0.0) {
        double ph, pl;
        two_prod_d(sh, sh, &ph, &pl);
        sl = ((w - ph) - pl) / (2.0 * sh);
    }
    z = sh * sh;
    *h = sh;
    *l = sl + ((sh * z) * pasin_d(z));
}

double gr_asin(double x)
{
    uint64_t ix = db(x);
    uint64_t ax = ix & 0x7fffffffffffffffull;
    double a = bd(ax), h, l, r;
    if (ax > 0x3ff0000000000000ull) {
        return nan_();
    }
    if (ax < 0x3e40000000000000ull) {
        return x;
    }
    if (ax <= 0x3fe0000000000000ull) {
        double z = x * x;
        return x + ((x * z) * pasin_d(z));
    }
    asin_half_d(a, &h, &l);
    h = sub2_d(PIO2_HI, PIO2_LO, 2.0 * h, 2.0 * l, &l);
    r = h + l;
    return (ix >> 63) ? -r : r;
}

double gr_acos(double x)
{
    uint64_t ix = db(x);
    uint64_t ax = ix & 0x7fffffffffffffffull;
    double a = bd(ax), h, l;
    if (ax > 0x3ff0000000000000ull) {
        return nan_();
    }
    if (ax <= 0x3fe0000000000000ull) {
        double z = x * x;
        h = sub2_d(PIO2_HI, PIO2_LO, x, (x * z) * pasin_d(z), &l);
        return h + l;
    }
    asin_half_d(a, &h, &l);
    if (ix >> 63) {
        h = sub2_d(PI_HI, PI_LO, 2.0 * h, 2.0 * l, &l);
        return h + l;
    }
    return (2.0 * h) + (2.0 * l);
}
