/*
 * fresnel.c - the smooth air-water interface: Fresnel reflectance,
 * mirror reflection and Snell refraction.
 *
 * Algorithm: the exact Fresnel equations for a non-absorbing dielectric
 * (Born & Wolf, "Principles of Optics", sec. 1.5.2; Hecht, "Optics",
 * eq. 4.42-4.43), unpolarised light taken as the mean of the s and p
 * reflectances:
 *   Rs = ((n_i cos_i - n_t cos_t) / (n_i cos_i + n_t cos_t))^2
 *   Rp = ((n_i cos_t - n_t cos_i) / (n_i cos_t + n_t cos_i))^2
 * with n_i = 1, n_t = eta (only the ratio matters) and cos_t from Snell's
 * law n_i sin_i = n_t sin_t. Refraction uses the vector form of Snell's law
 * (e.g. Pharr, Jakob, Humphreys, "Physically Based Rendering", 3rd ed.,
 * sec. 8.2.3): t = d / eta + (cos_i / eta - cos_t) n.
 *
 * Invariants: gr_fresnel_dielectric returns a value in [0, 1] for every
 * input, NaN included: a NaN cos_i or eta, eta <= 0 or eta = inf gives 1
 * (all light reflected, so a bad input never spreads NaN into an image and
 * never creates energy). cos_i is clamped to [0, 1]. Total internal reflection
 * (sin_t >= 1) gives exactly 1, and so does grazing incidence (cos_i = 0).
 * gr_refract returns a unit vector (renormalised once to absorb rounding).
 *
 * Determinism: only +, -, *, / and gr_sqrtf, so the same bits everywhere
 * under -ffp-contract=off. No state; thread-safe.
 */
#include "grotto/optics.h"

gr_real gr_fresnel_dielectric(gr_real cos_i, gr_real eta)
{
    gr_real sin2_i, sin2_t, cos_t, a, b, rs, rp;

    /* The NaN test is written as a negated comparison, which is false for
     * NaN, so NaN lands in the "reflect everything" branch. */
    if (!(eta > GR_R(0.0)) || !(eta <= FLT_MAX) || !(cos_i == cos_i)) {
        return GR_R(1.0); /* bad input; and R -> 1 as eta -> inf */
    }
    cos_i = gr_clampr(cos_i, GR_R(0.0), GR_R(1.0));
    if (cos_i <= GR_R(0.0)) {
        /* Grazing: both ratios tend to 1; computed directly because with
         * eta = 1 the formula would be 0 / 0. */
        return GR_R(1.0);
    }
    /* (1 - c)(1 + c) keeps sin^2 accurate near normal incidence. */
    sin2_i = (GR_R(1.0) - cos_i) * (GR_R(1.0) + cos_i);
    sin2_t = sin2_i / (eta * eta);
    if (!(sin2_t < GR_R(1.0))) {
        return GR_R(1.0); /* total internal reflection */
    }
    cos_t = gr_sqrtf(GR_R(1.0) - sin2_t);

    a = cos_i - (eta * cos_t);
    b = cos_i + (eta * cos_t);
    rs = (a / b) * (a / b);
    a = cos_t - (eta * cos_i);
    b = cos_t + (eta * cos_i);
    rp = (a / b) * (a / b);
    return gr_clampr(GR_R(0.5) * (rs + rp), GR_R(0.0), GR_R(1.0));
}

gr_vec3 gr_reflect(gr_vec3 d, gr_vec3 n)
{
    return gr_v3_madd(d, n, GR_R(-2.0) * gr_v3_dot(d, n));
}

int gr_refract(gr_vec3 d, gr_vec3 n, gr_real eta, gr_vec3 *t)
{
    gr_real r, cos_i, sin2_t, cos_t;
    gr_vec3 v;

    if (!(eta > GR_R(0.0))) {
        return 0; /* no medium: treat like total internal reflection */
    }
    r = GR_R(1.0) / eta;
    /* The contract wants d.n < 0; clamping keeps a direction that is
     * slightly on the wrong side through rounding well-defined (it is
     * refracted as if grazing) instead of producing garbage. */
    cos_i = gr_clampr(-gr_v3_dot(d, n), GR_R(0.0), GR_R(1.0));
    sin2_t = (r * r) * ((GR_R(1.0) - cos_i) * (GR_R(1.0) + cos_i));
    if (!(sin2_t <= GR_R(1.0))) {
        return 0; /* total internal reflection (or NaN) */
    }
    cos_t = gr_sqrtf(GR_R(1.0) - sin2_t);
    v = gr_v3_madd(gr_v3_scale(d, r), n, (r * cos_i) - cos_t);
    *t = gr_v3_normalize(v);
    return 1;
}
