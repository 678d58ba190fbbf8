/*
 * zonal.c - zonal functions (Henyey-Greenstein, clamped cosine, caps),
 * their rotation, Funk-Hecke convolution, windows against ringing, and the
 * minimum of a reconstruction over the sphere.
 *
 * A zonal function h(t), t = cos(theta) about SH z, has coefficients z_l =
 * 2 pi K_l integral_-1^1 h(t) P_l(t) dt at k = l(l+1), K_l = sqrt((2l + 1)
 * / (4 pi)). Turned to axis a it is sum_lm sqrt(4 pi / (2l + 1)) z_l
 * y_lm(a) y_lm (the addition theorem), and convolution f * h (Funk-Hecke;
 * Driscoll & Healy 1994, Ramamoorthi & Hanrahan 2001 eq. 8) multiplies
 * f_lm by sqrt(4 pi / (2l + 1)) h_l.
 * HG: p(t) = sum_l (2l + 1) / (4 pi) g^l P_l(t) (Henyey & Greenstein
 * 1941; the generating function of the P_l), so z_l = K_l g^l.
 * Clamped cosine: integral_0^1 t P_l(t) dt is 1/2, 1/3, 0 for odd l > 1 and
 * (-1)^(l/2 + 1) (l - 2)! / (2^l (l/2 - 1)! (l/2 + 1)!) for even l >= 2
 * (Ramamoorthi & Hanrahan 2001, eq. 19 with A_l = sqrt(4 pi / (2l + 1)) z_l).
 * Cap t >= c: integral_c^1 P_l = (P_(l-1)(c) - P_(l+1)(c)) / (2l + 1), from
 * (2l + 1) P_l = P_(l+1)' - P_(l-1)'.
 * Windows: the sigma factors of Fourier series (Lanczos, "Applied
 * Analysis", 1956) and the Hann(ing) taper, per band, as in Sloan 2008
 * sec. 6 ("windowing").
 * Determinism: closed forms and fixed-order loops only.
 */
#include "grotto/sh.h"

#define MAX_N (GR_SH_MAX_BANDS * GR_SH_MAX_BANDS)

static double band_k(int l) { return gr_sqrt((double)((2 * l) + 1) / (4.0 * GR_PI)); }

void gr_sh_zonal_hg(int L, double g, double *z)
{
    double gl = 1.0;
    int l = 0;
    if (L < 1 || L > GR_SH_MAX_BANDS || z == NULL || !(g > -1.0 && g < 1.0)) {
        return;
    }
    for (l = 0; l < L; l++) {
        z[l] = gl * band_k(l);
        gl *= g;
    }
}

void gr_sh_zonal_clamped_cos(int L, double *z)
{
    int l = 0;
    if (L < 1 || L > GR_SH_MAX_BANDS || z == NULL) {
        return;
    }
    for (l = 0; l < L; l++) {
        double in = 0.0;
        if (l == 0) {
            in = 0.5;
        } else if (l == 1) {
            in = 1.0 / 3.0;
        } else if ((l % 2) == 0) {
            /* (l-2)! / (2^l (l/2 - 1)! (l/2 + 1)!), all exact in double
             * for l < 16. */
            double num = 1.0, den = 1.0;
            int i = 0, h = l / 2;
            for (i = 2; i <= l - 2; i++) {
                num *= (double)i;
            }
            for (i = 0; i < l; i++) {
                den *= 2.0;
            }
            for (i = 2; i <= h - 1; i++) {
                den *= (double)i;
            }
            for (i = 2; i <= h + 1; i++) {
                den *= (double)i;
            }
            in = ((h % 2) == 1) ? (num / den) : -(num / den);
        }
        z[l] = 2.0 * GR_PI * band_k(l) * in;
    }
}

void gr_sh_zonal_cap(int L, double cos_alpha, double *z)
{
    double p[GR_SH_MAX_BANDS + 1];
    double c = cos_alpha;
    int l = 0;
    if (L < 1 || L > GR_SH_MAX_BANDS || z == NULL || !(c >= -1.0 && c <= 1.0)) {
        return;
    }
    /* P_0 .. P_L at c by Bonnet's recurrence. */
    p[0] = 1.0;
    p[1] = c;
    for (l = 1; l < L; l++) {
        p[l + 1] = ((((double)(2 * l) + 1.0) * c * p[l]) - ((double)l * p[l - 1])) / (double)(l + 1);
    }
    z[0] = 2.0 * GR_PI * band_k(0) * (1.0 - c);
    for (l = 1; l < L; l++) {
        z[l] = 2.0 * GR_PI * band_k(l) * (p[l - 1] - p[l + 1]) / (double)((2 * l) + 1);
    }
}

void gr_sh_zonal_rotate_d(int L, const double *z, double x, double y, double zc, double *out)
{
    int l = 0, m = 0;
    if (L < 1 || L > GR_SH_MAX_BANDS || z == NULL || out == NULL) {
        return;
    }
    gr_sh_eval_d(L, x, y, zc, out);
    for (l = 0; l < L; l++) {
        double f = gr_sqrt(4.0 * GR_PI / (double)((2 * l) + 1)) * z[l];
        for (m = -l; m <= l; m++) {
            out[(l * (l + 1)) + m] *= f;
        }
    }
}

void gr_sh_zonal_rotate_f(int L, const gr_real *z, gr_vec3 d, gr_real *out)
{
    int l = 0, m = 0;
    if (L < 1 || L > GR_SH_MAX_BANDS || z == NULL || out == NULL) {
        return;
    }
    gr_sh_eval_f(L, d, out);
    for (l = 0; l < L; l++) {
        gr_real f = gr_sqrtf(4.0f * GR_PIF / (float)((2 * l) + 1)) * z[l];
        for (m = -l; m <= l; m++) {
            out[(l * (l + 1)) + m] *= f;
        }
    }
}

void gr_sh_convolve_d(int L, const double *f, const double *h, double *out)
{
    int l = 0, m = 0;
    if (L < 1 || L > GR_SH_MAX_BANDS || f == NULL || h == NULL || out == NULL) {
        return;
    }
    for (l = 0; l < L; l++) {
        double s = gr_sqrt(4.0 * GR_PI / (double)((2 * l) + 1)) * h[l];
        for (m = -l; m <= l; m++) {
            out[(l * (l + 1)) + m] = s * f[(l * (l + 1)) + m];
        }
    }
}

void gr_sh_convolve_f(int L, const gr_real *f, const gr_real *h, gr_real *out)
{
    int l = 0, m = 0;
    if (L < 1 || L > GR_SH_MAX_BANDS || f == NULL || h == NULL || out == NULL) {
        return;
    }
    for (l = 0; l < L; l++) {
        gr_real s = gr_sqrtf(4.0f * GR_PIF / (float)((2 * l) + 1)) * h[l];
        for (m = -l; m <= l; m++) {
            out[(l * (l + 1)) + m] = s * f[(l * (l + 1)) + m];
        }
    }
}

void gr_sh_window_factors(gr_sh_window kind, int L, double *w)
{
    int l = 0;
    if (L < 1 || L > GR_SH_MAX_BANDS || w == NULL) {
        return;
    }
    if (kind != GR_SH_WINDOW_NONE && kind != GR_SH_WINDOW_HANNING &&
        kind != GR_SH_WINDOW_LANCZOS) {
        return;
    }
    for (l = 0; l < L; l++) {
        double t = GR_PI * (double)l / (double)L;
        if (kind == GR_SH_WINDOW_NONE || l == 0) {
            w[l] = 1.0;
        } else if (kind == GR_SH_WINDOW_HANNING) {
            w[l] = 0.5 * (1.0 + gr_cos(t));
        } else {
            w[l] = gr_sin(t) / t;
        }
    }
}

void gr_sh_window_apply_d(int L, const double *w, double *c)
{
    int l = 0, m = 0;
    if (L < 1 || L > GR_SH_MAX_BANDS || w == NULL || c == NULL) {
        return;
    }
    for (l = 0; l < L; l++) {
        for (m = -l; m <= l; m++) {
            c[(l * (l + 1)) + m] *= w[l];
        }
    }
}

/* The reconstruction at SH-frame angles (theta, phi); any real angles
 * give a point of the sphere, so the search below needs no clamping. */
static double value_at(int L, const double *c, double th, double ph, double *d)
{
    double st = gr_sin(th);
    d[0] = st * gr_cos(ph);  /* world x = SH x */
    d[1] = gr_cos(th);       /* world y = SH z */
    d[2] = -st * gr_sin(ph); /* world z = -SH y */
    return gr_sh_reconstruct_d(L, c, d[0], d[1], d[2]);
}

double gr_sh_min_value(int L, const double *c, int res, double *dir)
{
    double best = 0.0, bt = 0.0, bp = 0.0, h = 0.0, d[3], bd[3];
    int i = 0, j = 0, it = 0;

    if (L < 1 || L > GR_SH_MAX_BANDS || c == NULL || res < 8 || res > 4096) {
        return 0.0;
    }
    /* The poles first, then the grid; strict '<' keeps the first of equal
     * values, so the point found never depends on anything but c. */
    best = value_at(L, c, 0.0, 0.0, bd);
    {
        double v = value_at(L, c, GR_PI, 0.0, d);
        if (v < best) {
            best = v;
            bt = GR_PI;
            bd[0] = d[0];
            bd[1] = d[1];
            bd[2] = d[2];
        }
    }
    for (i = 0; i < res; i++) {
        double th = GR_PI * ((double)i + 0.5) / (double)res;
        for (j = 0; j < 2 * res; j++) {
            double ph = GR_PI * ((double)j + 0.5) / (double)res;
            double v = value_at(L, c, th, ph, d);
            if (v < best) {
                best = v;
                bt = th;
                bp = ph;
                bd[0] = d[0];
                bd[1] = d[1];
                bd[2] = d[2];
            }
        }
    }
    /* Pattern search (Hooke & Jeeves 1961, compass form) from the best grid
     * point: try the four neighbours at step h, move to the best strict
     * improvement, else halve h. */
    h = GR_PI / (double)res;
    for (it = 0; it < 20000 && h > 1e-10; it++) {
        static const double dt[4] = { 1.0, -1.0, 0.0, 0.0 };
        static const double dp[4] = { 0.0, 0.0, 1.0, -1.0 };
        double nb = best, nt = bt, np = bp, nd[3] = { bd[0], bd[1], bd[2] };
        int q = 0;
        for (q = 0; q < 4; q++) {
            double v = value_at(L, c, bt + (dt[q] * h), bp + (dp[q] * h), d);
            if (v < nb) {
                nb = v;
                nt = bt + (dt[q] * h);
                np = bp + (dp[q] * h);
                nd[0] = d[0];
                nd[1] = d[1];
                nd[2] = d[2];
            }
        }
        if (nb < best) {
            best = nb;
            bt = nt;
            bp = np;
            bd[0] = nd[0];
            bd[1] = nd[1];
            bd[2] = nd[2];
        } else {
            h *= 0.5;
        }
    }
    if (dir != NULL) {
        dir[0] = bd[0];
        dir[1] = bd[1];
        dir[2] = bd[2];
    }
    return best;
}
