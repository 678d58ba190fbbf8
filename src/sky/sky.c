/*
 * sky.c - the sky and the sun as the renderer sees them: checks the scene's
 * sky and sun, dispatches gr_sky_radiance on the kind of sky, and turns the
 * sun's irradiance into the radiance of its disc.
 *
 * Algorithm: constant sky = its colour; env map = intensity x bilinear
 * lookup (envmap.c); analytic = intensity x Preetham, Shirley & Smits 1999
 * (analytic.c). The sun (Kakuta et al.'s L^sun) is an irradiance E normal
 * to the beam; a disc of angular radius r has solid angle
 *   Omega = 2 pi (1 - cos r) = 4 pi sin^2(r / 2)
 * (the second form has no cancellation for the real sun's r = 0.27 deg) and
 * uniform radiance E / Omega, so that its radiance integrated over the disc
 * is E. A delta sun (r = 0) has no radiance: it is only ever sampled as a
 * direction with irradiance E.
 *
 * Invariants: after GR_OK, sky->sun_dir and sun->dir are unit; sky
 * radiance is finite and >= 0 for every direction (black for zero or NaN
 * d); sun->cos_radius = 1 - 2 sin^2(r / 2) so that the disc test and Omega
 * agree.
 *
 * Determinism: float only, grotto's math functions; the same bits
 * everywhere. gr_sky and gr_sun are read-only after init; thread-safe.
 */
#include "sky_int.h"

#define TURBIDITY_MIN GR_R(1.7)
#define TURBIDITY_MAX GR_R(10.0)
#define SUN_RADIUS_MAX GR_R(180.0)

static int finite3(gr_vec3 v)
{
    return gr_isfinitef(v.x) && gr_isfinitef(v.y) && gr_isfinitef(v.z);
}

/* >= 0 and finite in every channel (false for NaN). */
static int nonneg3(gr_vec3 v)
{
    return finite3(v) && v.x >= GR_R(0.0) && v.y >= GR_R(0.0) && v.z >= GR_R(0.0);
}

gr_status gr_sky_init(gr_sky *sky, const gr_sky_desc *desc, const gr_sun_desc *sun,
                      const gr_envmap *envmap, gr_error *err)
{
    gr_real l2;
    int k, i;

    /* Everything is checked before *sky is written, so a failed init leaves
     * it alone. Fields are assigned one by one: a whole-struct copy would
     * make the compiler call memcpy, which a freestanding target may lack. */
    if (sky == NULL || desc == NULL || sun == NULL) {
        return gr_error_set(err, GR_EINVAL, "sky: no sky, sky description or sun given");
    }
    l2 = gr_v3_dot(sun->direction, sun->direction);
    if (!(l2 > GR_R(0.0)) || !gr_isfinitef(l2)) {
        return gr_error_set(err, GR_EINVAL, "sun.direction must be a finite nonzero vector");
    }
    switch (desc->kind) {
    case GR_SKY_CONSTANT:
        if (!nonneg3(desc->color)) {
            return gr_error_set(err, GR_EINVAL, "sky.color must be finite and >= 0");
        }
        break;
    case GR_SKY_ENVMAP:
        if (envmap == NULL) {
            return gr_error_set(err, GR_EINVAL, "sky.envmap: no environment map loaded");
        }
        if (envmap->width < 1 || envmap->height < 1 || envmap->rgb == NULL) {
            return gr_error_set(err, GR_EINVAL, "sky.envmap: empty environment map (%d x %d)",
                                envmap->width, envmap->height);
        }
        if (!(desc->intensity >= GR_R(0.0)) || !gr_isfinitef(desc->intensity)) {
            return gr_error_set(err, GR_EINVAL, "sky.intensity must be finite and >= 0");
        }
        break;
    case GR_SKY_ANALYTIC:
        if (!(desc->intensity >= GR_R(0.0)) || !gr_isfinitef(desc->intensity)) {
            return gr_error_set(err, GR_EINVAL, "sky.intensity must be finite and >= 0");
        }
        if (!(desc->turbidity >= TURBIDITY_MIN && desc->turbidity <= TURBIDITY_MAX)) {
            return gr_error_set(err, GR_EINVAL, "sky.turbidity must be in [1.7, 10]");
        }
        break;
    default:
        return gr_error_set(err, GR_EINVAL, "sky.kind: unknown kind %d", (int)desc->kind);
    }

    sky->kind = desc->kind;
    sky->color = desc->color;
    sky->intensity = desc->intensity;
    sky->envmap = (desc->kind == GR_SKY_ENVMAP) ? envmap : NULL;
    sky->sun_dir = gr_v3_scale(sun->direction, GR_R(1.0) / gr_sqrtf(l2));
    for (k = 0; k < 3; k++) {
        for (i = 0; i < 5; i++) {
            sky->perez[k][i] = GR_R(0.0);
        }
        sky->zenith[k] = GR_R(0.0);
        sky->perez_scale[k] = GR_R(0.0);
    }
    sky->model_sun = sky->sun_dir;
    if (desc->kind == GR_SKY_ANALYTIC) {
        gr__sky_analytic_init(sky, desc->turbidity);
    }
    return GR_OK;
}

gr_vec3 gr_sky_radiance(const gr_sky *sky, gr_vec3 d)
{
    gr_vec3 black = gr_v3(GR_R(0.0), GR_R(0.0), GR_R(0.0));
    gr_real l2 = gr_v3_dot(d, d);

    if (!(l2 > GR_R(0.0)) || !gr_isfinitef(l2)) {
        return black;
    }
    switch (sky->kind) {
    case GR_SKY_CONSTANT:
        return sky->color;
    case GR_SKY_ENVMAP:
        /* The lookup normalises d itself. */
        return gr_v3_scale(gr_envmap_lookup(sky->envmap, d), sky->intensity);
    case GR_SKY_ANALYTIC:
        d = gr_v3_scale(d, GR_R(1.0) / gr_sqrtf(l2));
        return gr_v3_scale(gr__sky_analytic_radiance(sky, d), sky->intensity);
    }
    return black;
}

void gr_sun_init(gr_sun *sun, const gr_sun_desc *desc)
{
    gr_real r, s, omega, cr;

    sun->dir = gr_v3_normalize(desc->direction);
    sun->irradiance = desc->radiance;
    sun->cos_radius = GR_R(1.0);
    sun->radiance = gr_v3(GR_R(0.0), GR_R(0.0), GR_R(0.0));
    r = desc->angular_radius;
    if (!(r > GR_R(0.0))) {
        return; /* delta sun (NaN and negative radii count as 0) */
    }
    r = gr_minr(r, SUN_RADIUS_MAX) * (GR_PIF / GR_R(180.0));
    s = gr_sinf(GR_R(0.5) * r);
    omega = GR_R(4.0) * GR_PIF * s * s;
    cr = GR_R(1.0) - (GR_R(2.0) * s * s);
    if (!(omega > GR_R(0.0)) || !(cr < GR_R(1.0))) {
        /* A radius so small (below about 0.02 degrees) that its cosine
         * rounds to 1: no direction could hit the disc, so it is a delta. */
        return;
    }
    sun->cos_radius = cr;
    sun->radiance = gr_v3_scale(desc->radiance, GR_R(1.0) / omega);
}

gr_vec3 gr_sun_radiance(const gr_sun *sun, gr_vec3 d)
{
    if (sun->cos_radius < GR_R(1.0) && gr_v3_dot(d, sun->dir) >= sun->cos_radius) {
        return sun->radiance;
    }
    return gr_v3(GR_R(0.0), GR_R(0.0), GR_R(0.0));
}
