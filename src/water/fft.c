/*
 * fft.c - grotto's own complex FFT, any power-of-two size, float, split
 * real/imaginary arrays, in place: what the spectral ocean (spectrum.c) is
 * synthesised with.
 *
 * Algorithm: iterative radix-2 decimation in time (Cooley & Tukey 1965):
 * permute into bit-reversed order, then log2(n) stages of butterflies
 *   a' = a + w b,  b' = a - w b,  w = exp(-+2 pi i j / 2h)
 * for half-spans h = 1, 2, 4, ..., done two stages per pass over memory
 * (radix 2^2: half the memory traffic, and with the quarter-turn twiddle
 * exact, three complex multiplications per four points; a single radix-2
 * stage first when log2 n is odd). The core transforms along the slow axis
 * of an n x m block whose "elements" are rows of m contiguous floats, so
 * each butterfly is a loop over m contiguous floats with one twiddle: a
 * 1-D transform is m = 1; a 2-D transform is the columns (m = n), a
 * transpose, the columns again, a transpose back. The long contiguous
 * inner loops, written four explicit lanes at a time, are what lets gcc and
 * clang use SIMD at -O2, without changing a bit (element-wise IEEE
 * operations give the same result in any lane). (Transforming strips
 * of 16-64 columns in a cache-resident buffer instead of transposing was
 * measured slower: the transposed copies cost more than the cache saves.)
 *
 * Invariants: the plan's twiddles are w_j = exp(-2 pi i j / n) for
 * j < n/2, computed in double with grotto's gr_cos/gr_sin and rounded
 * once to float; the stage of half-span h uses w_{j n / 2h}. Nothing is
 * scaled.
 *
 * Determinism: the twiddles are the same bits everywhere (gr_cos/gr_sin
 * are deterministic and the rounding to float is IEEE); every output is
 * the result of the same sequence of float operations on every platform
 * (no fused multiply-add under -ffp-contract=off; the unrolled inner
 * loops do the same operations per element as a plain loop).
 */
#include "grotto/water.h"
#include "water_int.h"

static int log2_exact(int n)
{
    int l = 0;
    if (n < 1) {
        return -1;
    }
    while ((1 << l) < n && l <= GR_FFT_MAX_LOG2) {
        l++;
    }
    return ((1 << l) == n && l <= GR_FFT_MAX_LOG2) ? l : -1;
}

size_t gr_fft_plan_size(int n)
{
    size_t half = 0;
    if (log2_exact(n) < 0) {
        return 0;
    }
    half = (n >= 2) ? (size_t)(n / 2) : 1u;
    return (2u * half * sizeof(float)) + ((size_t)n * sizeof(uint32_t));
}

gr_status gr_fft_plan_init(gr_fft_plan *p, int n, void *mem, size_t size, gr_error *err)
{
    int l = log2_exact(n), j = 0;
    size_t half = 0;
    float *tr = NULL, *ti = NULL;
    uint32_t *rev = NULL;
    if (p == NULL || mem == NULL) {
        return gr_error_set(err, GR_EINVAL, "gr_fft_plan_init: no plan or no memory");
    }
    if (l < 0) {
        return gr_error_set(err, GR_EINVAL, "FFT size %d is not a power of two in [1, 65536]", n);
    }
    if (((uintptr_t)mem % sizeof(float)) != 0) {
        return gr_error_set(err, GR_EINVAL, "gr_fft_plan_init: memory not aligned for float");
    }
    if (size < gr_fft_plan_size(n)) {
        return gr_error_set(err, GR_ERANGE, "gr_fft_plan_init: %zu bytes given, %zu needed", size,
                            gr_fft_plan_size(n));
    }
    half = (n >= 2) ? (size_t)(n / 2) : 1u;
    tr = (float *)mem;
    ti = tr + half;
    rev = (uint32_t *)(void *)(ti + half);
    tr[0] = 1.0f;
    ti[0] = 0.0f;
    for (j = 1; j < n / 2; j++) {
        /* In double, then one rounding: the float table is then within
         * half an ulp of exp(-2 pi i j/n) up to gr_cos/gr_sin's tiny error,
         * and the quarter-turn entries come out exact (cos(pi/2) ~ 6e-17
         * rounds to a tiny float, so pin the exact ones). */
        if (4 * j == n) {
            tr[j] = 0.0f;
            ti[j] = -1.0f;
        } else {
            double a = (2.0 * GR_PI * (double)j) / (double)n;
            tr[j] = (float)gr_cos(a);
            ti[j] = (float)(-gr_sin(a));
        }
    }
    for (j = 0; j < n; j++) {
        uint32_t r = 0, v = (uint32_t)j;
        int b = 0;
        for (b = 0; b < l; b++) {
            r = (r << 1) | (v & 1u);
            v >>= 1;
        }
        rev[j] = r;
    }
    p->n = n;
    p->log2n = l;
    p->tw_re = tr;
    p->tw_im = ti;
    p->rev = rev;
    gr_error_clear(err);
    return GR_OK;
}

/* Swaps rows a and b (m floats each). */
static void swap_rows(float *GR_RESTRICT a, float *GR_RESTRICT b, size_t m)
{
    size_t c = 0;
    if ((m & 3u) == 0) {
        for (c = 0; c < m; c += 4) {
            float t0 = a[c], t1 = a[c + 1], t2 = a[c + 2], t3 = a[c + 3];
            a[c] = b[c];
            a[c + 1] = b[c + 1];
            a[c + 2] = b[c + 2];
            a[c + 3] = b[c + 3];
            b[c] = t0;
            b[c + 1] = t1;
            b[c + 2] = t2;
            b[c + 3] = t3;
        }
        return;
    }
    for (c = 0; c < m; c++) {
        float t = a[c];
        a[c] = b[c];
        b[c] = t;
    }
}

/* The first stage (h = 1, w = 1) has no multiplications: a +- b. */
static void butterfly1(float *GR_RESTRICT ar, float *GR_RESTRICT ai, float *GR_RESTRICT br,
                       float *GR_RESTRICT bi, size_t m)
{
    size_t c = 0, l = 0;
    if ((m & 3u) == 0) {
        for (c = 0; c < m; c += 4) {
            for (l = c; l < c + 4; l++) {
                float xr = ar[l], xi = ai[l], yr = br[l], yi = bi[l];
                ar[l] = xr + yr;
                ai[l] = xi + yi;
                br[l] = xr - yr;
                bi[l] = xi - yi;
            }
        }
        return;
    }
    for (c = 0; c < m; c++) {
        float xr = ar[c], xi = ai[c], yr = br[c], yi = bi[c];
        ar[c] = xr + yr;
        ai[c] = xi + yi;
        br[c] = xr - yr;
        bi[c] = xi - yi;
    }
}

/* Two radix-2 stages at once (half-spans h and 2h) on rows a, b, c, d =
 * a + h, a + 2h, a + 3h: stage h pairs (a, b) and (c, d) with w1, stage 2h
 * pairs (a, c) with w2 and (b, d) with w3 = w2 exp(-+i pi/2) = -+i w2, so
 * the fourth product is the third's partner rotated by a quarter turn
 * (a swap and a sign, sg = +1 forward, -1 inverse: exact): three complex
 * multiplications per four points, as in radix 4, in one pass over memory.
 * The order of each element's operations is fixed: the same bits on every
 * platform. */
#define BFLY4_BODY(E)                                                                         \
    do {                                                                                      \
        float xar = ar[E], xai = ai[E], xbr = br[E], xbi = bi[E];                             \
        float xcr = cr[E], xci = ci[E], xdr = dr[E], xdi = di[E];                             \
        float tr = (xbr * w1r) - (xbi * w1i), ti = (xbr * w1i) + (xbi * w1r);                 \
        float ur = (xdr * w1r) - (xdi * w1i), ui = (xdr * w1i) + (xdi * w1r);                 \
        float pa_r = xar + tr, pa_i = xai + ti, pb_r = xar - tr, pb_i = xai - ti;             \
        float pc_r = xcr + ur, pc_i = xci + ui, pd_r = xcr - ur, pd_i = xci - ui;             \
        float sr = (pc_r * w2r) - (pc_i * w2i), si = (pc_r * w2i) + (pc_i * w2r);             \
        float qr = (pd_r * w2r) - (pd_i * w2i), qi = (pd_r * w2i) + (pd_i * w2r);             \
        float vr = sg * qi, vi = -(sg * qr);                                                  \
        ar[E] = pa_r + sr;                                                                    \
        ai[E] = pa_i + si;                                                                    \
        cr[E] = pa_r - sr;                                                                    \
        ci[E] = pa_i - si;                                                                    \
        br[E] = pb_r + vr;                                                                    \
        bi[E] = pb_i + vi;                                                                    \
        dr[E] = pb_r - vr;                                                                    \
        di[E] = pb_i - vi;                                                                    \
    } while (0)

static void butterfly4(float *GR_RESTRICT ar, float *GR_RESTRICT ai, float *GR_RESTRICT br,
                       float *GR_RESTRICT bi, float *GR_RESTRICT cr, float *GR_RESTRICT ci,
                       float *GR_RESTRICT dr, float *GR_RESTRICT di, size_t m, float w1r,
                       float w1i, float w2r, float w2i, float sg)
{
    size_t e = 0;
    if ((m & 3u) == 0) {
        /* four explicit lanes per iteration: gcc's -O2 (which vectorises
         * only loops needing no remainder) and clang both turn them into
         * one SIMD operation each; a plain loop would be scalar with gcc,
         * blocks of 8 inner iterations scalar with clang */
        for (e = 0; e < m; e += 4) {
            BFLY4_BODY(e);
            BFLY4_BODY(e + 1);
            BFLY4_BODY(e + 2);
            BFLY4_BODY(e + 3);
        }
        return;
    }
    for (e = 0; e < m; e++) {
        BFLY4_BODY(e);
    }
}

/* The first radix-4 pass (h = 1): w1 = w2 = 1, so only additions and the
 * quarter turn. */
#define BFLY4_FIRST_BODY(E)                                                                   \
    do {                                                                                      \
        float xar = ar[E], xai = ai[E], xbr = br[E], xbi = bi[E];                             \
        float xcr = cr[E], xci = ci[E], xdr = dr[E], xdi = di[E];                             \
        float pa_r = xar + xbr, pa_i = xai + xbi, pb_r = xar - xbr, pb_i = xai - xbi;         \
        float pc_r = xcr + xdr, pc_i = xci + xdi, pd_r = xcr - xdr, pd_i = xci - xdi;         \
        float vr = sg * pd_i, vi = -(sg * pd_r);                                              \
        ar[E] = pa_r + pc_r;                                                                  \
        ai[E] = pa_i + pc_i;                                                                  \
        cr[E] = pa_r - pc_r;                                                                  \
        ci[E] = pa_i - pc_i;                                                                  \
        br[E] = pb_r + vr;                                                                    \
        bi[E] = pb_i + vi;                                                                    \
        dr[E] = pb_r - vr;                                                                    \
        di[E] = pb_i - vi;                                                                    \
    } while (0)

static void butterfly4_first(float *GR_RESTRICT ar, float *GR_RESTRICT ai, float *GR_RESTRICT br,
                             float *GR_RESTRICT bi, float *GR_RESTRICT cr, float *GR_RESTRICT ci,
                             float *GR_RESTRICT dr, float *GR_RESTRICT di, size_t m, float sg)
{
    size_t e = 0;
    if ((m & 3u) == 0) {
        for (e = 0; e < m; e += 4) {
            BFLY4_FIRST_BODY(e);
            BFLY4_FIRST_BODY(e + 1);
            BFLY4_FIRST_BODY(e + 2);
            BFLY4_FIRST_BODY(e + 3);
        }
        return;
    }
    for (e = 0; e < m; e++) {
        BFLY4_FIRST_BODY(e);
    }
}

/* n-point transforms along the slow axis of the n x m block. */
static void fft_slow_axis(const gr_fft_plan *p, float *re, float *im, size_t m, int inverse)
{
    size_t n = (size_t)p->n, i = 0, h = 0;
    for (i = 0; i < n; i++) {
        size_t j = p->rev[i];
        if (i < j) {
            swap_rows(re + (i * m), re + (j * m), m);
            swap_rows(im + (i * m), im + (j * m), m);
        }
    }
    h = 1;
    if ((p->log2n & 1) != 0) {
        /* an odd number of stages: one plain radix-2 stage (w = 1) first */
        for (i = 0; i < n; i += 2) {
            butterfly1(re + (i * m), im + (i * m), re + ((i + 1) * m), im + ((i + 1) * m), m);
        }
        h = 2;
    }
    for (; h < n; h *= 4) {
        size_t step1 = n / (2 * h), step2 = n / (4 * h), base = 0, j = 0;
        const float sg = inverse ? -1.0f : 1.0f;
        for (base = 0; base < n; base += 4 * h) {
            if (h == 1) {
                size_t a = base * m;
                butterfly4_first(re + a, im + a, re + a + m, im + a + m, re + a + (2 * m),
                                 im + a + (2 * m), re + a + (3 * m), im + a + (3 * m), m, sg);
                continue;
            }
            for (j = 0; j < h; j++) {
                size_t a = (base + j) * m, b = a + (h * m), c = b + (h * m), d = c + (h * m);
                float w1r = p->tw_re[j * step1], w1i = p->tw_im[j * step1];
                float w2r = p->tw_re[j * step2], w2i = p->tw_im[j * step2];
                if (inverse) {
                    w1i = -w1i;
                    w2i = -w2i;
                }
                butterfly4(re + a, im + a, re + b, im + b, re + c, im + c, re + d, im + d, m, w1r,
                           w1i, w2r, w2i, sg);
            }
        }
    }
}

void gr_fft_1d(const gr_fft_plan *p, float *re, float *im, int inverse)
{
    if (p == NULL || re == NULL || im == NULL) {
        return;
    }
    fft_slow_axis(p, re, im, 1u, inverse);
}

/* In-place transpose of an n x n array, in 32 x 32 blocks for the cache. */
static void transpose(float *a, size_t n)
{
    size_t bi = 0, bj = 0, i = 0, j = 0;
    const size_t B = 32;
    for (bi = 0; bi < n; bi += B) {
        for (bj = bi; bj < n; bj += B) {
            size_t ie = (bi + B < n) ? bi + B : n, je = (bj + B < n) ? bj + B : n;
            for (i = bi; i < ie; i++) {
                for (j = (bj == bi) ? i + 1 : bj; j < je; j++) {
                    float t = a[(i * n) + j];
                    a[(i * n) + j] = a[(j * n) + i];
                    a[(j * n) + i] = t;
                }
            }
        }
    }
}

void gr_fft_2d(const gr_fft_plan *p, float *re, float *im, int inverse)
{
    size_t n = 0;
    if (p == NULL || re == NULL || im == NULL) {
        return;
    }
    n = (size_t)p->n;
    fft_slow_axis(p, re, im, n, inverse); /* along r, every column at once */
    transpose(re, n);
    transpose(im, n);
    fft_slow_axis(p, re, im, n, inverse); /* along c */
    transpose(re, n);
    transpose(im, n);
}
