/*
 * spectrum.c - the spectral ocean of Tessendorf ("Simulating Ocean Water",
 * SIGGRAPH course notes 2001): a periodic square patch of side P whose
 * height is a sum of N x N plane waves with random amplitudes drawn from
 * an ocean spectrum, synthesised for each time with inverse 2-D FFTs
 * (fft.c), tiled over the sea.
 *
 * Algorithm. Wave vectors k = (2 pi / P) (i, j), i, j in (-N/2, N/2)
 * (the Nyquist row and column are left out, so every field stays exactly
 * real), k != 0. With S(k) the directional spectrum (m^4, below) and
 * dk = 2 pi / P:
 *   h~0(k)   = (g1 + i g2) sqrt(S(k) dk^2) / 2,   g1, g2 ~ N(0, 1)
 *   H(k, t)  = h~0(k) e^{-i w t} + conj(h~0(-k)) e^{+i w t},  w^2 = g |k|
 *   h(x, t)  = sum_k H(k, t) e^{i k.x}                        (Tessendorf 3.3)
 * so E[h^2] = sum_k S(k) dk^2 exactly, and that sum approaches the
 * integral of S as the patch grows and the grid refines. (Tessendorf's
 * e^{+i w t} on h~0(k) moves waves against k; the sign here moves them
 * along k, with the wind.) The slopes are the transforms of i k H (exact
 * derivatives of the band-limited field, Tessendorf eq. 37); the choppy
 * displacement is D = sum_k -i (k/|k|) H e^{i k.x}, scaled by lambda
 * (Tessendorf sec. 3.4, eq. 44), and its derivatives are the transforms
 * of (k_a k_b / |k|) H. Eight real fields, packed two per complex FFT
 * (A + iB transforms to A~ + iB~; both real, so they separate exactly):
 * 4 FFTs with choppiness, 2 without.
 *
 * Spectra (S(k) = F(|k|) D(theta) / |k|, F the omnidirectional wavenumber
 * spectrum, D(theta) = (2/pi) cos^2(theta) for waves within 90 degrees of
 * the wind, 0 against it, so that the integral of D is 1):
 *   Phillips (Phillips 1958; the form of Tessendorf eq. 40):
 *     F(k) = (alpha / 2) k^-3 exp(-1 / (k L)^2), L = U^2 / g, alpha = 8.1e-3,
 *     so the height variance is alpha L^2 / 4.
 *   JONSWAP (Hasselmann et al. 1973), in angular frequency:
 *     S(w) = alpha g^2 w^-5 exp(-5/4 (wp/w)^4) gamma^r,
 *     r = exp(-(w - wp)^2 / (2 sigma^2 wp^2)), gamma = 3.3,
 *     sigma = 0.07 (w <= wp) or 0.09, with the fetch laws
 *     alpha = 0.076 chi^-0.22, wp = 22 (g^2 / (U F))^(1/3), chi = g F / U^2;
 *     F(k) = S(w(k)) dw/dk, dw/dk = g / (2 w).
 *
 * Sampling: bilinear in the patch, with the texel index wrapped modulo N,
 * so the surface is periodic in x and z with period P.
 *
 * Invariants: the layout in the caller's block is fixed by gr__ocean_size;
 * fields[] always holds the patch of the last update; planes not produced
 * (no choppiness) stay zero.
 *
 * Determinism: h~0 is a pure function of (seed, i, j): Box-Muller on two
 * uniforms from gr_hash64 of (seed, i, j), computed in double with
 * gr_log/gr_cos/gr_sin, then rounded; it does not depend on N or P, so a
 * finer grid keeps the coarse grid's waves. The phases w t are reduced
 * modulo 2 pi in double before the float cos/sin. The FFT is
 * deterministic (fft.c).
 */
#include "water_int.h"

#define ALPHA_PHILLIPS 8.1e-3 /* Phillips' equilibrium constant */
#define JONSWAP_GAMMA 3.3

static int n2_index(int n, int a) { return (a < n / 2) ? a : a - n; }

double gr__spectrum_density(const gr_waves_desc *d, double kx, double kz)
{
    const double g = (double)GR_WAVES_G;
    double k2 = (kx * kx) + (kz * kz), k = 0.0, a = 0.0, wx = 0.0, wz = 0.0, c = 0.0, f = 0.0;
    double u = (double)d->wind_speed;
    if (!(k2 > 0.0)) {
        return 0.0;
    }
    k = gr_sqrt(k2);
    a = (double)d->wind_direction * (GR_PI / 180.0);
    wx = gr_sin(a);
    wz = -gr_cos(a);
    c = ((kx * wx) + (kz * wz)) / k; /* cos(theta) to the wind */
    if (!(c > 0.0)) {
        return 0.0;
    }
    if (d->spectrum == GR_SPECTRUM_PHILLIPS) {
        double l = (u * u) / g, kl = k * l;
        f = (0.5 * ALPHA_PHILLIPS) / (k2 * k) * gr_exp(-1.0 / (kl * kl));
    } else {
        double fetch = (double)d->fetch;
        double chi = (g * fetch) / (u * u);
        double alpha = 0.076 * gr_pow(chi, -0.22);
        double wp = 22.0 * gr_pow((g * g) / (u * fetch), 1.0 / 3.0);
        double w = gr_sqrt(g * k), sigma = (w <= wp) ? 0.07 : 0.09;
        double q = wp / w, q2 = q * q, dw = (w - wp) / (sigma * wp);
        double r = gr_exp(-0.5 * dw * dw);
        double w2 = w * w;
        double sw = ((alpha * g * g) / (w2 * w2 * w)) * gr_exp(-1.25 * q2 * q2) *
                    gr_pow(JONSWAP_GAMMA, r);
        f = sw * (g / (2.0 * w));
    }
    return (f * ((2.0 / GR_PI) * c * c)) / k;
}

/* cos and sin of p = -w t, for every (i, j) of the patch at each update
 * (the hot part of the update besides the FFTs): p is reduced to
 * r in [-pi/4, pi/4] and a quadrant in double (accurate for any t), then
 * Taylor polynomials in float through x^9 and x^10, whose truncation
 * error (< 3e-9 at pi/4) is below float rounding: about 1 ulp, cheaper
 * than the correctly rounded gr_sinf/gr_cosf. */
static void sincos_neg_wt(double w, double t, float *c, float *s)
{
    const double two_over_pi = 0.63661977236758134308;
    const double pio2_hi = 1.57079632673412561417; /* pi/2 to 33 bits */
    const double pio2_lo = 6.07710050650619224932e-11; /* pi/2 - pio2_hi */
    double x = -(w * t), q = gr_floor((x * two_over_pi) + 0.5);
    double rd = (x - (q * pio2_hi)) - (q * pio2_lo);
    double q4 = q - (4.0 * gr_floor(q * 0.25));
    float r = (float)rd, r2 = r * r;
    float ps = 1.0f / 362880.0f, pc = -1.0f / 3628800.0f, sn = 0.0f, cn = 0.0f;
    /* Horner, innermost term first */
    ps = (-1.0f / 5040.0f) + (r2 * ps);
    ps = (1.0f / 120.0f) + (r2 * ps);
    ps = (-1.0f / 6.0f) + (r2 * ps);
    sn = r * (1.0f + (r2 * ps));
    pc = (1.0f / 40320.0f) + (r2 * pc);
    pc = (-1.0f / 720.0f) + (r2 * pc);
    pc = (1.0f / 24.0f) + (r2 * pc);
    pc = -0.5f + (r2 * pc);
    cn = 1.0f + (r2 * pc);
    switch ((int)q4) {
    case 1: /* x = r + pi/2 */
        *c = -sn;
        *s = cn;
        break;
    case 2:
        *c = -cn;
        *s = -sn;
        break;
    case 3:
        *c = sn;
        *s = -cn;
        break;
    default:
        *c = cn;
        *s = sn;
        break;
    }
}

size_t gr__ocean_size(int n)
{
    size_t nn = (size_t)n * (size_t)n, h = (size_t)(n / 2 + 1) * (size_t)(n / 2 + 1);
    return GR__ALIGN16(gr_fft_plan_size(n)) + (2u * GR__ALIGN16(nn * sizeof(float))) +
           GR__ALIGN16(h * sizeof(double)) + (3u * GR__ALIGN16(h * sizeof(float))) +
           (8u * GR__ALIGN16(nn * sizeof(float)));
}

/* Two standard normal deviates for wave (i, j): Box-Muller (1958). */
static void gauss2(uint32_t seed, int i, int j, double *g1, double *g2)
{
    uint64_t base = ((uint64_t)seed << 32) | ((uint64_t)(uint16_t)i << 16) | (uint64_t)(uint16_t)j;
    uint64_t h = gr_hash64(base);
    uint64_t h1 = gr_hash64(h ^ 0x9e3779b97f4a7c15ULL), h2 = gr_hash64(h ^ 0xc2b2ae3d27d4eb4fULL);
    double u1 = 1.0 - (double)gr_hash_unit(h1); /* (0, 1]: log stays finite */
    double u2 = (double)gr_hash_unit(h2);
    double r = gr_sqrt(-2.0 * gr_log(u1));
    *g1 = r * gr_cos(2.0 * GR_PI * u2);
    *g2 = r * gr_sin(2.0 * GR_PI * u2);
}

gr_status gr__ocean_init(gr__ocean *o, const gr_waves_desc *desc, uint32_t seed, void *mem,
                         size_t size, gr_error *err)
{
    int n = desc->resolution, r = 0, c = 0;
    size_t nn = (size_t)n * (size_t)n, hn = (size_t)(n / 2 + 1), h = hn * hn, i = 0;
    unsigned char *p = (unsigned char *)mem;
    double dk = (2.0 * GR_PI) / (double)desc->patch;
    gr_status st = GR_OK;
    if (size < gr__ocean_size(n)) {
        return gr_error_set(err, GR_ERANGE, "gr_waves_init: memory too small for the patch");
    }
    o->n = n;
    o->size = desc->patch;
    o->inv_texel = (gr_real)((double)n / (double)desc->patch);
    o->choppy = desc->choppy;
    o->has_chop = desc->choppy > 0.0f;
    st = gr_fft_plan_init(&o->plan, n, p, gr_fft_plan_size(n), err);
    if (st != GR_OK) {
        return st;
    }
    p += GR__ALIGN16(gr_fft_plan_size(n));
    o->h0_re = (float *)(void *)p;
    p += GR__ALIGN16(nn * sizeof(float));
    o->h0_im = (float *)(void *)p;
    p += GR__ALIGN16(nn * sizeof(float));
    o->omega = (double *)(void *)p;
    p += GR__ALIGN16(h * sizeof(double));
    o->cs_c = (float *)(void *)p;
    p += GR__ALIGN16(h * sizeof(float));
    o->cs_s = (float *)(void *)p;
    p += GR__ALIGN16(h * sizeof(float));
    o->inv_k = (float *)(void *)p;
    p += GR__ALIGN16(h * sizeof(float));
    o->fields = (float *)(void *)p;
    for (i = 0; i < 8u * GR__ALIGN16(nn * sizeof(float)) / sizeof(float); i++) {
        o->fields[i] = 0.0f;
    }
    for (r = 0; r < n; r++) {
        for (c = 0; c < n; c++) {
            int ki = n2_index(n, c), kj = n2_index(n, r);
            size_t at = ((size_t)r * (size_t)n) + (size_t)c;
            o->h0_re[at] = 0.0f;
            o->h0_im[at] = 0.0f;
            if ((ki == -n / 2) || (kj == -n / 2) || (ki == 0 && kj == 0)) {
                continue;
            }
            {
                double s = gr__spectrum_density(desc, dk * (double)ki, dk * (double)kj);
                double g1 = 0.0, g2 = 0.0, amp = 0.0;
                if (!(s > 0.0)) {
                    continue;
                }
                gauss2(seed, ki, kj, &g1, &g2);
                amp = 0.5 * gr_sqrt(s) * dk;
                o->h0_re[at] = (float)(g1 * amp);
                o->h0_im[at] = (float)(g2 * amp);
            }
        }
    }
    for (r = 0; r <= n / 2; r++) {
        for (c = 0; c <= n / 2; c++) {
            double k = dk * gr_sqrt((double)((r * r) + (c * c)));
            o->omega[((size_t)r * hn) + (size_t)c] = gr_sqrt((double)GR_WAVES_G * k);
            o->inv_k[((size_t)r * hn) + (size_t)c] = (k > 0.0) ? (float)(1.0 / k) : 0.0f;
        }
    }
    return GR_OK;
}

void gr__ocean_update(gr__ocean *o, double t)
{
    const int n = o->n;
    const size_t nn = (size_t)n * (size_t)n, hn = (size_t)(n / 2 + 1);
    const float dk = (float)((2.0 * GR_PI) / (double)o->size);
    float *f0 = o->fields, *f1 = f0 + nn, *f2 = f1 + nn, *f3 = f2 + nn, *f4 = f3 + nn;
    float *f5 = f4 + nn, *f6 = f5 + nn, *f7 = f6 + nn;
    int r = 0, c = 0;
    /* cos, sin of -w t, once per (|i|, |j|) with j >= i (w is symmetric) */
    for (r = 0; r <= n / 2; r++) {
        for (c = 0; c <= r; c++) {
            float cc = 0.0f, ss = 0.0f;
            sincos_neg_wt(o->omega[((size_t)r * hn) + (size_t)c], t, &cc, &ss);
            o->cs_c[((size_t)r * hn) + (size_t)c] = cc;
            o->cs_s[((size_t)r * hn) + (size_t)c] = ss;
            o->cs_c[((size_t)c * hn) + (size_t)r] = cc;
            o->cs_s[((size_t)c * hn) + (size_t)r] = ss;
        }
    }
    for (r = 0; r < n; r++) {
        int kj = n2_index(n, r), rm = (n - r) & (n - 1);
        size_t aj = (size_t)((kj < 0) ? -kj : kj);
        float kz = dk * (float)kj;
        for (c = 0; c < n; c++) {
            int ki = n2_index(n, c), cm = (n - c) & (n - 1);
            size_t at = ((size_t)r * (size_t)n) + (size_t)c;
            size_t mt = ((size_t)rm * (size_t)n) + (size_t)cm;
            size_t ai = (size_t)((ki < 0) ? -ki : ki);
            float kx = dk * (float)ki;
            float cc = o->cs_c[(aj * hn) + ai], ss = o->cs_s[(aj * hn) + ai];
            float ar = o->h0_re[at], a_i = o->h0_im[at], br = o->h0_re[mt], b_i = o->h0_im[mt];
            /* H = a e^{i p} + conj(b) e^{-i p}, p = -w t (see the top) */
            float hr = ((ar + br) * cc) - ((a_i + b_i) * ss);
            float hi = ((ar - br) * ss) + ((a_i - b_i) * cc);
            float ik = o->inv_k[(aj * hn) + ai]; /* 1/|k|, 0 at k = 0 */
            float ux = kx * ik, uz = kz * ik;
            float qxx = kx * ux, qzz = kz * uz, qxz = kx * uz;
            /* A plane pair (A, B) holds A~ + i B~: re = A.re - B.im,
             * im = A.im + B.re. The coefficients: h: H; dh/dx: i kx H;
             * dh/dz: i kz H; Dx: -i (kx/k) H; Dz: -i (kz/k) H;
             * dDa/db: (ka kb / k) H. */
            f0[at] = hr - (kx * hr); /* (h, dh/dx) */
            f1[at] = hi - (kx * hi);
            f2[at] = -(kz * hi) - (qxx * hi); /* (dh/dz, dDx/dx) */
            f5[at] = (kz * hr) + (qxx * hr);
            if (o->has_chop) {
                f3[at] = (ux * hi) + (uz * hr); /* (Dx, Dz) */
                f4[at] = (uz * hi) - (ux * hr);
                f6[at] = (qzz * hr) - (qxz * hi); /* (dDz/dz, dDx/dz) */
                f7[at] = (qzz * hi) + (qxz * hr);
            }
        }
    }
    gr_fft_2d(&o->plan, f0, f1, 1);
    gr_fft_2d(&o->plan, f2, f5, 1);
    if (o->has_chop) {
        gr_fft_2d(&o->plan, f3, f4, 1);
        gr_fft_2d(&o->plan, f6, f7, 1);
    }
}

void gr__ocean_eval(const gr__ocean *o, gr_real x, gr_real z, gr_real d[3], gr_real jx[3],
                    gr_real jz[3])
{
    const int n = o->n;
    const size_t nn = (size_t)n * (size_t)n;
    const float *f = o->fields;
    gr_real u = x * o->inv_texel, v = z * o->inv_texel;
    gr_real fu = gr_floorf(u), fv = gr_floorf(v);
    gr_real tx = u - fu, tz = v - fv;
    /* The texel index modulo n, in float: fu and n floor(fu / n) are
     * exact integers (n is a power of two) and their difference, in
     * [0, n), is exact too (Sterbenz), so any finite x wraps exactly. */
    gr_real nf = (gr_real)n, inv_n = 1.0f / (gr_real)n;
    gr_real mu = fu - (nf * gr_floorf(fu * inv_n)), mv = fv - (nf * gr_floorf(fv * inv_n));
    size_t c0 = (size_t)(int)mu & (size_t)(n - 1), r0 = (size_t)(int)mv & (size_t)(n - 1);
    size_t c1 = (c0 + 1u) & (size_t)(n - 1), r1 = (r0 + 1u) & (size_t)(n - 1);
    size_t a00 = (r0 * (size_t)n) + c0, a01 = (r0 * (size_t)n) + c1;
    size_t a10 = (r1 * (size_t)n) + c0, a11 = (r1 * (size_t)n) + c1;
    gr_real w00 = (1.0f - tx) * (1.0f - tz), w01 = tx * (1.0f - tz);
    gr_real w10 = (1.0f - tx) * tz, w11 = tx * tz;
    gr_real v8[8];
    gr_real lam = o->choppy;
    int q = 0;
    for (q = 0; q < 8; q++) {
        const float *p = f + ((size_t)q * nn);
        v8[q] = (((w00 * p[a00]) + (w01 * p[a01])) + (w10 * p[a10])) + (w11 * p[a11]);
    }
    d[0] = lam * v8[3];
    d[1] = v8[0];
    d[2] = lam * v8[4];
    jx[0] = lam * v8[5];
    jx[1] = v8[1];
    jx[2] = lam * v8[7];
    jz[0] = lam * v8[7];
    jz[1] = v8[2];
    jz[2] = lam * v8[6];
}
