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

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_OPTICS_H */
