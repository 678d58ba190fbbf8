/*
 * analytic.c - the built-in clear sky: Preetham, Shirley & Smits,
 * "A Practical Analytic Model for Daylight", SIGGRAPH 99 (Computer
 * Graphics Proceedings, pp. 91-100).
 *
 * Algorithm. Each of luminance Y and chromaticity x, y follows the Perez
 * et al. (1993) all-weather distribution, relative to its zenith value:
 *   F(theta, gamma) = (1 + A exp(B / cos theta)) (1 + C exp(D gamma) + E cos^2 gamma)
 *   Y(theta, gamma) = Y_z F_Y(theta, gamma) / F_Y(0, theta_s)   (same for x, y)
 * theta = zenith angle of the view direction, gamma = angle between view and
 * sun, theta_s = sun zenith angle. The coefficients A..E are linear in the
 * turbidity T (the paper's Appendix 2, entered again here from the paper):
 *   Y: A =  0.1787 T - 1.4630   B = -0.3554 T + 0.4275   C = -0.0227 T + 5.3251
 *      D =  0.1206 T - 2.5771   E = -0.0670 T + 0.3703
 *   x: A = -0.0193 T - 0.2592   B = -0.0665 T + 0.0008   C = -0.0004 T + 0.2125
 *      D = -0.0641 T - 0.8989   E = -0.0033 T + 0.0452
 *   y: A = -0.0167 T - 0.2608   B = -0.0950 T + 0.0092   C = -0.0079 T + 0.2102
 *      D = -0.0441 T - 1.6537   E = -0.0109 T + 0.0529
 * Zenith luminance (kcd/m^2), with chi = (4/9 - T/120)(pi - 2 theta_s):
 *   Y_z = (4.0453 T - 4.9710) tan(chi) - 0.2155 T + 2.4192
 * Zenith chromaticity: x_z = [T^2 T 1] Mx [theta_s^3 theta_s^2 theta_s 1]^T,
 *   Mx = [ 0.00166 -0.00375  0.00209 0      ]
 *        [-0.02903  0.06377 -0.03202 0.00394]
 *        [ 0.11693 -0.21196  0.06052 0.25886]
 *   My = [ 0.00275 -0.00610  0.00317 0      ]
 *        [-0.04214  0.08970 -0.04153 0.00516]
 *        [ 0.15346 -0.26756  0.06670 0.26688]
 * Then xyY -> XYZ (X = x Y / y, Z = (1 - x - y) Y / y) -> linear sRGB with
 * the IEC 61966-2-1 (sRGB, Rec. 709 primaries, D65 white) matrix
 *   R =  3.2406 X - 1.5372 Y - 0.4986 Z
 *   G = -0.9689 X + 1.8758 Y + 0.0415 Z
 *   B =  0.0557 X - 0.2040 Y + 1.0570 Z
 *
 * Units: luminance in the scene's unit is Y in kcd/m^2 divided by 10, so a
 * clear day sky is of order 0.1 to 1 at intensity 1 (docs/sky.md).
 *
 * Validity rules (docs/sky.md): the model is fitted for a sun above the
 * horizon, so the sun used here has its elevation clamped to >= 0 (same
 * azimuth); the model is meaningless below the horizon, so a direction with
 * d.y < 0 gets half the value of the horizon point at its azimuth, a
 * stand-in for the ground. cos(theta) is kept >= 1e-6 and B / cos(theta)
 * >= -80 so the horizon is its own limit (exp(-80) ~ 2e-35, and B < 0 for
 * every T >= 1.7) with no division by zero; RGB is clamped to >= 0 since a
 * few chromaticities fall a hair outside the sRGB gamut.
 *
 * Determinism: float only, built from +, -, *, / and grotto's gr_expf,
 * gr_acosf, gr_tanf, gr_sqrtf, so the same bits on every platform.
 * Read-only after init; thread-safe.
 */
#include "sky_int.h"

enum { CH_Y = 0, CH_X = 1, CH_YC = 2 }; /* luminance, chromaticity x, y */

/* The paper's Perez coefficients: [channel][A..E][slope, offset]. */
static const gr_real perez_t[3][5][2] = {
    { { 0.1787f, -1.4630f }, { -0.3554f, 0.4275f }, { -0.0227f, 5.3251f }, { 0.1206f, -2.5771f }, { -0.0670f, 0.3703f } },
    { { -0.0193f, -0.2592f }, { -0.0665f, 0.0008f }, { -0.0004f, 0.2125f }, { -0.0641f, -0.8989f }, { -0.0033f, 0.0452f } },
    { { -0.0167f, -0.2608f }, { -0.0950f, 0.0092f }, { -0.0079f, 0.2102f }, { -0.0441f, -1.6537f }, { -0.0109f, 0.0529f } }
};

/* The paper's zenith chromaticity matrices: rows T^2, T, 1; columns
 * theta_s^3, theta_s^2, theta_s, 1. */
static const gr_real zenith_x[3][4] = {
    { 0.00166f, -0.00375f, 0.00209f, 0.0f },
    { -0.02903f, 0.06377f, -0.03202f, 0.00394f },
    { 0.11693f, -0.21196f, 0.06052f, 0.25886f }
};
static const gr_real zenith_y[3][4] = {
    { 0.00275f, -0.00610f, 0.00317f, 0.0f },
    { -0.04214f, 0.08970f, -0.04153f, 0.00516f },
    { 0.15346f, -0.26756f, 0.06670f, 0.26688f }
};

#define MIN_COS_THETA GR_R(1e-6)
#define MIN_EXP_ARG GR_R(-80.0)

/* The Perez function F for coefficients c[0..4] at cos(theta), gamma and
 * cos(gamma). */
static gr_real perez(const gr_real *c, gr_real cos_theta, gr_real gamma, gr_real cos_gamma)
{
    gr_real a = c[1] / gr_maxr(cos_theta, MIN_COS_THETA);
    gr_real f1 = GR_R(1.0) + (c[0] * gr_expf(gr_maxr(a, MIN_EXP_ARG)));
    gr_real f2 = GR_R(1.0) + (c[2] * gr_expf(c[3] * gamma)) + (c[4] * cos_gamma * cos_gamma);
    return f1 * f2;
}

/* [T^2 T 1] m [t^3 t^2 t 1]^T */
static gr_real zenith_chroma(const gr_real m[3][4], gr_real T, gr_real t)
{
    gr_real tv[4], row[3];
    int i;
    tv[0] = t * t * t;
    tv[1] = t * t;
    tv[2] = t;
    tv[3] = GR_R(1.0);
    for (i = 0; i < 3; i++) {
        row[i] = (m[i][0] * tv[0]) + (m[i][1] * tv[1]) + (m[i][2] * tv[2]) + (m[i][3] * tv[3]);
    }
    return (T * T * row[0]) + (T * row[1]) + row[2];
}

void gr__sky_analytic_init(gr_sky *sky, gr_real turbidity)
{
    gr_real T = turbidity, theta_s, chi;
    gr_vec3 s = sky->sun_dir;
    int k, i;

    /* The sun the model sees: elevation clamped to >= 0, same azimuth. A
     * sun straight below has no azimuth; -z (azimuth 0) is as good as any. */
    if (s.y < GR_R(0.0)) {
        s.y = GR_R(0.0);
        if (!(gr_v3_dot(s, s) > GR_R(0.0))) {
            s = gr_v3(GR_R(0.0), GR_R(0.0), GR_R(-1.0));
        }
        s = gr_v3_normalize(s);
    }
    sky->model_sun = s;
    theta_s = gr_acosf(gr_clampr(s.y, GR_R(0.0), GR_R(1.0)));

    for (k = 0; k < 3; k++) {
        for (i = 0; i < 5; i++) {
            sky->perez[k][i] = (perez_t[k][i][0] * T) + perez_t[k][i][1];
        }
    }
    chi = ((GR_R(4.0) / GR_R(9.0)) - (T / GR_R(120.0))) * (GR_PIF - (GR_R(2.0) * theta_s));
    sky->zenith[CH_Y] = (((GR_R(4.0453) * T) - GR_R(4.9710)) * gr_tanf(chi)) - (GR_R(0.2155) * T)
                        + GR_R(2.4192);
    sky->zenith[CH_X] = zenith_chroma(zenith_x, T, theta_s);
    sky->zenith[CH_YC] = zenith_chroma(zenith_y, T, theta_s);
    for (k = 0; k < 3; k++) {
        /* F(0, theta_s): the view at the zenith is theta_s from the sun. */
        sky->perez_scale[k] = sky->zenith[k] / perez(sky->perez[k], GR_R(1.0), theta_s, s.y);
    }
}

gr_vec3 gr__sky_analytic_radiance(const gr_sky *sky, gr_vec3 d)
{
    gr_real dim = GR_R(1.0), cos_gamma, gamma, Y, x, y, X, Z, r, g, b;

    if (d.y < GR_R(0.0)) {
        /* Below the horizon: the horizon point of the same azimuth, dimmed.
         * Straight down has no azimuth; use -z. */
        d.y = GR_R(0.0);
        if (!(gr_v3_dot(d, d) > GR_R(0.0))) {
            d = gr_v3(GR_R(0.0), GR_R(0.0), GR_R(-1.0));
        }
        d = gr_v3_normalize(d);
        dim = GR_R(0.5);
    }
    cos_gamma = gr_clampr(gr_v3_dot(d, sky->model_sun), GR_R(-1.0), GR_R(1.0));
    gamma = gr_acosf(cos_gamma);
    Y = sky->perez_scale[CH_Y] * perez(sky->perez[CH_Y], d.y, gamma, cos_gamma);
    x = sky->perez_scale[CH_X] * perez(sky->perez[CH_X], d.y, gamma, cos_gamma);
    y = sky->perez_scale[CH_YC] * perez(sky->perez[CH_YC], d.y, gamma, cos_gamma);

    /* kcd/m^2 -> the scene's unit (docs/sky.md), and the ground dimming. */
    Y = Y * (GR_R(0.1) * dim);
    if (!(y > GR_R(0.0))) {
        return gr_v3(GR_R(0.0), GR_R(0.0), GR_R(0.0)); /* never for 1.7 <= T <= 10 */
    }
    X = (x / y) * Y;
    Z = ((GR_R(1.0) - x - y) / y) * Y;
    r = (GR_R(3.2406) * X) - (GR_R(1.5372) * Y) - (GR_R(0.4986) * Z);
    g = (GR_R(-0.9689) * X) + (GR_R(1.8758) * Y) + (GR_R(0.0415) * Z);
    b = (GR_R(0.0557) * X) - (GR_R(0.2040) * Y) + (GR_R(1.0570) * Z);
    return gr_v3(gr_maxr(r, GR_R(0.0)), gr_maxr(g, GR_R(0.0)), gr_maxr(b, GR_R(0.0)));
}
