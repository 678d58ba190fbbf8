/*
 * fxmath.c - the integer functions of the fixed-point path.
 *
 * e^-x and 2^x go through 2^-f on a table of 257 points in f = [0, 1]
 * (fx_tables.h), linear in between: the relative error of the
 * interpolation is at most (ln 2 / 256)^2 / 8 = 9e-7, below the Q2.30
 * rounding of a value near 1. log2 likewise on log2(1 + f). docs/fixed.md
 * lists every function's error.
 */
#include "fx_int.h"
#include "fx_tables.h"

int gr__fx_clz64(uint64_t v)
{
    int n = 0;
    if (v == 0) {
        return 64;
    }
    while ((v & ((uint64_t)1 << 63)) == 0) {
        v <<= 1;
        n++;
    }
    return n;
}

uint32_t gr__fx_isqrt64(uint64_t v)
{
    uint64_t r = 0, bit = (uint64_t)1 << 62;
    while (bit > v) {
        bit >>= 2;
    }
    while (bit != 0) {
        if (v >= r + bit) {
            v -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return (uint32_t)r;
}

int32_t gr__fx_div(int64_t num, int64_t den)
{
    int neg = 0;
    uint64_t n = 0, d = 0, q = 0, r = 0;
    if (den < 0) {
        num = -num;
        den = -den;
    }
    if (num < 0) {
        neg = 1;
        num = -num;
    }
    n = (uint64_t)num;
    d = (uint64_t)den;
    /* keep d below 2^47 so that the remainder shifted by 16 fits */
    while (d >= ((uint64_t)1 << 47)) {
        d >>= 1;
        n >>= 1;
    }
    if (d == 0) {
        return neg ? -0x7fffffff : 0x7fffffff;
    }
    q = n / d;
    r = n % d;
    if (q >= ((uint64_t)1 << 15)) {
        return neg ? -0x7fffffff : 0x7fffffff;
    }
    q = (q << 16) + ((r << 16) / d);
    if (q > 0x7fffffffu) {
        q = 0x7fffffffu;
    }
    return neg ? -(int32_t)q : (int32_t)q;
}

/* 2^-y for y >= 0 in Q32.32, Q2.30: the table at the top 8 bits of the
 * fraction, linear in the next 16. */
static uint32_t exp2_neg32(uint64_t y)
{
    uint64_t n = y >> 32;
    uint32_t f = (uint32_t)y, i = f >> 24, w = (f >> 8) & 0xffffu;
    uint32_t a = 0, b = 0, v = 0;
    if (n >= 31) {
        return 0;
    }
    a = fx_exp2_neg[i];
    b = fx_exp2_neg[i + 1];
    v = a - (uint32_t)((((uint64_t)(a - b) * w) + 32768u) >> 16);
    return (v + ((1u << n) >> 1)) >> n;
}

uint32_t gr__fx_exp2_neg(uint32_t y)
{
    return exp2_neg32((uint64_t)y << 16);
}

uint32_t gr__fx_exp_neg(int32_t x)
{
    /* y = x log2(e) in Q32.32, log2(e) in Q2.30 */
    uint64_t y = 0;
    if (x <= 0) {
        return FX_ONE30;
    }
    y = ((uint64_t)(uint32_t)x * 1549082005u) >> 14;
    if (y >= ((uint64_t)31 << 32)) {
        return 0;
    }
    return exp2_neg32(y);
}

uint32_t gr__fx_exp2(int32_t x)
{
    /* 2^x = 2^(n + 1) 2^-(1 - f) with n = floor(x), f its fraction */
    int32_t n = (int32_t)fx_sar(x, 16);
    uint32_t f = (uint32_t)(x - (n * FX_ONE));
    uint32_t m = (f == 0) ? FX_ONE30 : gr__fx_exp2_neg((uint32_t)FX_ONE - f) * 2u; /* Q2.30 of 2^f */
    int sh = 14 - (int)n;                                              /* Q30 -> Q16 times 2^n */
    if (n >= 15) {
        return 0xffffffffu;
    }
    if (sh >= 31) {
        return 0;
    }
    if (sh <= 0) {
        uint64_t v = (uint64_t)m << (-sh);
        return fx_sat32(v);
    }
    return (m + (1u << (sh - 1))) >> sh;
}

int32_t gr__fx_log2(uint64_t v, int sh)
{
    int z = gr__fx_clz64(v), e = 63 - z;
    uint64_t f = 0;
    uint32_t i = 0, w = 0, a = 0, b = 0;
    /* v = 2^e (1 + f), f in [0, 1) as 24 bits: the table at the top 8,
     * linear in the other 16 */
    f = (e >= 24) ? ((v >> (e - 24)) & 0xffffffu) : ((v << (24 - e)) & 0xffffffu);
    i = (uint32_t)(f >> 16);
    w = (uint32_t)(f & 0xffffu);
    a = fx_log2_1p[i];
    b = fx_log2_1p[i + 1];
    return ((e - sh) * FX_ONE) + (int32_t)(a + (uint32_t)((((uint64_t)(b - a) * w) + 32768u) >> 16));
}

int gr__fx_normalize(int32_t *v)
{
    int64_t l2 = ((int64_t)v[0] * v[0]) + ((int64_t)v[1] * v[1]) + ((int64_t)v[2] * v[2]);
    uint32_t l = gr__fx_isqrt64((uint64_t)l2); /* Q16.16 */
    int k = 0;
    if (l == 0) {
        return 0;
    }
    for (k = 0; k < 3; k++) {
        v[k] = gr__fx_div(v[k], (int64_t)l);
    }
    return 1;
}

/* m reduced below 2^31 in magnitude, e raised to match. */
static void reduce(int64_t *m, int *e)
{
    while (*m >= ((int64_t)1 << 31) || *m <= -((int64_t)1 << 31)) {
        *m = fx_sar(*m, 1);
        (*e)++;
    }
}

fx_xf gr__fx_xf_mul(fx_xf a, int64_t b, int be)
{
    reduce(&a.m, &a.e);
    reduce(&b, &be);
    return fx_xf_of(a.m * b, a.e + be);
}

uint32_t gr__fx_xf_rad(fx_xf a, int rs)
{
    int s = a.e + rs;
    if (a.m <= 0) {
        return 0;
    }
    if (s >= 0) {
        if (s >= 32 || a.m > (int64_t)(0xffffffffu >> s)) {
            return 0xffffffffu;
        }
        return (uint32_t)(a.m << s);
    }
    if (s <= -63) {
        return 0;
    }
    return fx_sat32((uint64_t)fx_rsh(a.m, -s));
}

int32_t gr__fx_sin(uint32_t turn)
{
    /* 1024 steps a turn, linear in the next 16 bits: error 5e-6 */
    uint32_t i = turn >> 22, w = (turn >> 6) & 0xffffu;
    int32_t a = fx_sin[i], b = fx_sin[i + 1];
    return a + (int32_t)fx_rsh((int64_t)(b - a) * (int64_t)w, 16);
}
