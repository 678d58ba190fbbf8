/*
 * grotto/optics.h - the air-water interface: Fresnel, reflection and
 * refraction. Pure functions of gr_real; no allocation; thread-safe.
 */
#ifndef GROTTO_OPTICS_H
#define GROTTO_OPTICS_H

#include "grotto/core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Exact unpolarised Fresnel reflectance of a smooth dielectric interface,
 * the mean of the s and p reflectances (Born & Wolf; Hecht, "Optics",
 * eq. 4.42-4.43). cos_i = cosine of the angle between the incident
 * direction and the normal on the incident side, in [0, 1]; eta = n_t / n_i
 * (1.33 for air into water, 1/1.33 for water into air). Beyond the critical
 * angle (only when eta < 1) returns 1: total internal reflection. The
 * transmittance is 1 - R. */
GR_API gr_real gr_fresnel_dielectric(gr_real cos_i, gr_real eta);

/* Mirror direction of d about the unit normal n: d - 2 (d.n) n. */
GR_API gr_vec3 gr_reflect(gr_vec3 d, gr_vec3 n);

/* Refraction (Snell) of the unit direction d through the interface with
 * unit normal n facing the incident side (d.n < 0), eta = n_t / n_i.
 * Returns 1 and the unit refracted direction in *t, or 0 on total internal
 * reflection (and *t untouched). */
GR_API int gr_refract(gr_vec3 d, gr_vec3 n, gr_real eta, gr_vec3 *t);

/* ---- water: optical properties and the phase function (optics/water.c) ---- */

/* Inherent optical properties of a homogeneous water body, per RGB channel
 * (x = red, y = green, z = blue, taken at 600, 550 and 450 nm; see
 * docs/optics.md), in 1/m: sigma_a absorption, sigma_s scattering; the
 * extinction is sigma_t = sigma_a + sigma_s. g is the one Henyey-Greenstein
 * asymmetry parameter of the whole medium: the effective mean cosine of the
 * mix of molecular scattering (g = 0) and particle scattering (g_p = 0.924),
 * weighted by the scattering coefficients of all three channels:
 *   g = g_p * sum_c (b_c - b_w,c) / sum_c b_c,
 * b_w the molecular (pure-water) part of b. Pure water has g = 0. */
typedef struct gr_water_optics {
    gr_vec3 sigma_a, sigma_s;
    gr_real g;
} gr_water_optics;

/* The number of named presets, and the name of preset i (0 <= i < count;
 * NULL outside). The names: "pure", "clear-ocean", "jerlov-I", "jerlov-IA",
 * "jerlov-IB", "jerlov-II", "jerlov-III", "jerlov-1C", "jerlov-3C",
 * "jerlov-5C", "jerlov-7C", "jerlov-9C" (sources in docs/optics.md). */
GR_API int gr_water_preset_count(void);
GR_API const char *gr_water_preset_name(int i);

/* Fills *out with the preset called name (ASCII case ignored). GR_EINVAL,
 * *out untouched and a message listing the valid names, for an unknown name;
 * GR_EINVAL for a NULL name or out. err may be NULL. */
GR_API gr_status gr_water_preset(const char *name, gr_water_optics *out, gr_error *err);

/* Henyey-Greenstein phase function (Henyey & Greenstein 1941), normalised
 * over the sphere (integral p dw = 1):
 *   p(t) = (1 - g^2) / (4 pi (1 + g^2 - 2 g t)^(3/2)),
 * t = cos theta between the incident and the scattered propagation
 * directions (t = 1: straight on), g the mean cosine. Consistent with
 * gr_sh_zonal_hg (sh.h). g is clamped to [-GR_HG_G_MAX, GR_HG_G_MAX] and
 * t to [-1, 1]; a NaN g counts as 0 (isotropic), a NaN t gives 0. */
#define GR_HG_G_MAX GR_R(0.999)
GR_API gr_real gr_phase_hg(gr_real cos_theta, gr_real g);

/* cos theta drawn from the Henyey-Greenstein distribution by inverting its
 * CDF, for u uniform in [0, 1): u = 0 gives -1, u -> 1 gives 1, and the
 * result never decreases as u grows. g = 0 gives 2u - 1 exactly; the formula used has
 * no division by g, so it is accurate for every g. g is clamped as in
 * gr_phase_hg (NaN: 0), u to [0, 1] (NaN: 0.5); the result is in [-1, 1]. */
GR_API gr_real gr_phase_hg_sample(gr_real u, gr_real g);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_OPTICS_H */
