/*
 * basis.c - the real spherical harmonics y_lm: fast polynomials (L <= 6)
 * and the normalised recurrence (any L <= GR_SH_MAX_BANDS), double and
 * float.
 *
 * Convention (docs/sh.md): Sloan, "Stupid Spherical Harmonics (SH) Tricks"
 * (2008), with the Condon-Shortley phase inside P_l^m:
 *     y_l0 = K_l^0 P_l^0(cos t),
 *     y_lm = sqrt(2) K_l^m cos(m phi) P_l^m(cos t),   m > 0
 *     y_l-m = sqrt(2) K_l^m sin(m phi) P_l^m(cos t),  m > 0
 *     K_l^m = sqrt((2l + 1) / (4 pi) (l - m)! / (l + m)!).
 * Frames: SH (x, y, z) = world (x, -z, y), a right-handed map with SH z up.
 *
 * Cartesian form: with C_m + i S_m = (x + i y)^m = sin^m t e^(i m phi),
 * y_lm = A_l^m(z) C_m and y_l-m = A_l^m(z) S_m, where A_l^m = N_lm
 * P_l^m / sin^m t is a polynomial in z. So neither evaluator needs trig,
 * and both are regular at the poles.
 * Recurrence (the normalised form of the standard three-term recurrence
 * for associated Legendre functions, e.g. Press et al., "Numerical
 * Recipes", 3rd ed., sec. 6.7, divided through by sin^m t):
 *     A_0^0 = 1 / sqrt(4 pi)
 *     A_1^1 = -sqrt(3) A_0^0,  A_m^m = -sqrt((2m + 1) / (2m)) A_(m-1)^(m-1)
 *     A_(m+1)^m = sqrt(2m + 3) z A_m^m
 *     A_l^m = a_lm (z A_(l-1)^m - b_lm A_(l-2)^m),
 *     a_lm = sqrt((4 l^2 - 1) / (l^2 - m^2)),
 *     b_lm = sqrt(((l - 1)^2 - m^2) / (4 (l - 1)^2 - 1)).
 * (The sqrt(2) of m > 0 enters at A_1^1.) Stable upward in l for every m.
 * Polynomials: tools/gen_sh_poly.py expands A_l^m exactly (rationals
 * times one square root) into sh_poly.h.
 *
 * Determinism: straight-line +, -, * and the IEEE sqrt (gr_sqrt), no
 * data-dependent order.
 */
#include "grotto/sh.h"

#include "sh_poly.h"

/* C_m, S_m of the SH-frame direction, m < L. */
static void powers_d(int L, double x, double y, double *c, double *s)
{
    int m = 0;
    c[0] = 1.0;
    s[0] = 0.0;
    for (m = 1; m < L; m++) {
        c[m] = (x * c[m - 1]) - (y * s[m - 1]);
        s[m] = (x * s[m - 1]) + (y * c[m - 1]);
    }
}

static void powers_f(int L, float x, float y, float *c, float *s)
{
    int m = 0;
    c[0] = 1.0f;
    s[0] = 0.0f;
    for (m = 1; m < L; m++) {
        c[m] = (x * c[m - 1]) - (y * s[m - 1]);
        s[m] = (x * s[m - 1]) + (y * c[m - 1]);
    }
}

/* The recurrence in the SH frame. For each m it walks l = m .. L-1,
 * keeping the last two A_l^m. */
static void rec_d(int L, double x, double y, double z, double *out)
{
    double c[GR_SH_MAX_BANDS], s[GR_SH_MAX_BANDS];
    double amm = 0.0;
    int m = 0, l = 0;

    powers_d(L, x, y, c, s);
    amm = 1.0 / gr_sqrt(4.0 * GR_PI);
    for (m = 0; m < L; m++) {
        double a_prev = 0.0, a_cur = 0.0;
        if (m == 1) {
            amm = -gr_sqrt(3.0) * amm;
        } else if (m > 1) {
            amm = -gr_sqrt((double)((2 * m) + 1) / (double)(2 * m)) * amm;
        }
        for (l = m; l < L; l++) {
            double a = 0.0;
            if (l == m) {
                a = amm;
            } else if (l == m + 1) {
                a = gr_sqrt((double)((2 * m) + 3)) * z * amm;
            } else {
                double fl = (double)l, fm = (double)m, fl1 = (double)(l - 1);
                double alm = gr_sqrt(((4.0 * fl * fl) - 1.0) / ((fl * fl) - (fm * fm)));
                double blm = gr_sqrt(((fl1 * fl1) - (fm * fm)) / ((4.0 * fl1 * fl1) - 1.0));
                a = alm * ((z * a_cur) - (blm * a_prev));
            }
            a_prev = a_cur;
            a_cur = a;
            if (m == 0) {
                out[l * (l + 1)] = a;
            } else {
                out[(l * (l + 1)) + m] = a * c[m];
                out[(l * (l + 1)) - m] = a * s[m];
            }
        }
    }
}

/* The same in float: every step rounds to float, so this is the reference
 * for what a float evaluator can achieve (about 1e-6 relative). */
static void rec_f(int L, float x, float y, float z, float *out)
{
    float c[GR_SH_MAX_BANDS], s[GR_SH_MAX_BANDS];
    float amm = 0.0f;
    int m = 0, l = 0;

    powers_f(L, x, y, c, s);
    amm = 1.0f / gr_sqrtf(4.0f * GR_PIF);
    for (m = 0; m < L; m++) {
        float a_prev = 0.0f, a_cur = 0.0f;
        if (m == 1) {
            amm = -gr_sqrtf(3.0f) * amm;
        } else if (m > 1) {
            amm = -gr_sqrtf((float)((2 * m) + 1) / (float)(2 * m)) * amm;
        }
        for (l = m; l < L; l++) {
            float a = 0.0f;
            if (l == m) {
                a = amm;
            } else if (l == m + 1) {
                a = gr_sqrtf((float)((2 * m) + 3)) * z * amm;
            } else {
                float fl = (float)l, fm = (float)m, fl1 = (float)(l - 1);
                float alm = gr_sqrtf(((4.0f * fl * fl) - 1.0f) / ((fl * fl) - (fm * fm)));
                float blm = gr_sqrtf(((fl1 * fl1) - (fm * fm)) / ((4.0f * fl1 * fl1) - 1.0f));
                a = alm * ((z * a_cur) - (blm * a_prev));
            }
            a_prev = a_cur;
            a_cur = a;
            if (m == 0) {
                out[l * (l + 1)] = a;
            } else {
                out[(l * (l + 1)) + m] = a * c[m];
                out[(l * (l + 1)) - m] = a * s[m];
            }
        }
    }
}

/* World (x, y, z) -> SH (x, -z, y) happens at each entry point below. */

void gr_sh_eval_rec_d(int L, double x, double y, double z, double *out)
{
    if (L < 1 || L > GR_SH_MAX_BANDS || out == NULL) {
        return;
    }
    rec_d(L, x, -z, y, out);
}

void gr_sh_eval_rec_f(int L, gr_vec3 d, gr_real *out)
{
    if (L < 1 || L > GR_SH_MAX_BANDS || out == NULL) {
        return;
    }
    rec_f(L, d.x, -d.z, d.y, out);
}

void gr_sh_eval_poly_d(int L, double x, double y, double z, double *out)
{
    if (L < 1 || L > SH_POLY_MAX_BANDS || out == NULL) {
        return;
    }
    poly_eval_d(L, x, -z, y, out);
}

void gr_sh_eval_poly_f(int L, gr_vec3 d, gr_real *out)
{
    if (L < 1 || L > SH_POLY_MAX_BANDS || out == NULL) {
        return;
    }
    poly_eval_f(L, d.x, -d.z, d.y, out);
}

void gr_sh_eval_d(int L, double x, double y, double z, double *out)
{
    if (L <= SH_POLY_MAX_BANDS) {
        gr_sh_eval_poly_d(L, x, y, z, out);
    } else {
        gr_sh_eval_rec_d(L, x, y, z, out);
    }
}

void gr_sh_eval_f(int L, gr_vec3 d, gr_real *out)
{
    if (L <= SH_POLY_MAX_BANDS) {
        gr_sh_eval_poly_f(L, d, out);
    } else {
        gr_sh_eval_rec_f(L, d, out);
    }
}

gr_status gr_sh_eval_dir_d(int L, double x, double y, double z, double *out, gr_error *err)
{
    double n2 = 0.0, inv = 0.0;
    if (out == NULL) {
        return gr_error_set(err, GR_EINVAL, "sh eval: NULL output");
    }
    if (L < 1 || L > GR_SH_MAX_BANDS) {
        return gr_error_set(err, GR_EINVAL, "bands L must be 1..%d", GR_SH_MAX_BANDS);
    }
    if (!gr_isfinite(x) || !gr_isfinite(y) || !gr_isfinite(z)) {
        return gr_error_set(err, GR_EINVAL, "direction must be finite");
    }
    /* Scale by the largest component first, so neither tiny nor huge
     * inputs under- or overflow the squared length. */
    {
        double ax = (x < 0.0) ? -x : x, ay = (y < 0.0) ? -y : y, az = (z < 0.0) ? -z : z;
        double mx = (ax > ay) ? ax : ay;
        mx = (mx > az) ? mx : az;
        if (!(mx > 0.0)) {
            return gr_error_set(err, GR_EINVAL, "direction must not be zero");
        }
        x /= mx;
        y /= mx;
        z /= mx;
    }
    n2 = (x * x) + (y * y) + (z * z);
    inv = 1.0 / gr_sqrt(n2);
    gr_sh_eval_d(L, x * inv, y * inv, z * inv, out);
    gr_error_clear(err);
    return GR_OK;
}
