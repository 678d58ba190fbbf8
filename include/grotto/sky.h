/*
 * grotto/sky.h - light from above: the sun, the sky (equirectangular
 * environment map, built-in analytic clear sky, or a constant).
 *
 * Memory: a gr_envmap points at caller-owned floats (io/ loads one); a
 * gr_sky is a small value that points at its env map, which must outlive it.
 * Threads: gr_sky_radiance is read-only and may run concurrently.
 */
#ifndef GROTTO_SKY_H
#define GROTTO_SKY_H

#include "grotto/core.h"
#include "grotto/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/* An equirectangular environment map, y up, right-handed. For a unit
 * direction d: u = (atan2(d.x, -d.z) + pi) / (2 pi), v = acos(d.y) / pi;
 * column = u * width, row = v * height, row 0 at the top (the zenith).
 * Texel (c, r) covers [c, c+1) x [r, r+1), its centre at (c + 0.5, r + 0.5). */
typedef struct gr_envmap {
    int width, height; /* texels, >= 1 */
    float *rgb;        /* 3 * width * height floats, rows top to bottom */
} gr_envmap;

/* Bilinear lookup of radiance along d (need not be unit; zero or NaN gives
 * black). Wraps around in u, clamps in v. */
GR_API gr_vec3 gr_envmap_lookup(const gr_envmap *map, gr_vec3 d);

/* The (u, v) of the convention above for a unit direction, each in [0, 1]. */
GR_API void gr_envmap_uv(gr_vec3 d, gr_real *u, gr_real *v);

/* The sky as used while rendering. */
typedef struct gr_sky {
    gr_sky_kind kind;
    gr_vec3 color;            /* constant radiance */
    gr_real intensity;        /* scale of analytic and envmap */
    const gr_envmap *envmap;  /* GR_SKY_ENVMAP only; not owned */
    gr_vec3 sun_dir;          /* unit, toward the sun */
    /* Analytic model state (Preetham, Shirley, Smits 1999), set by
     * gr_sky_init for GR_SKY_ANALYTIC (zero for the other kinds): the Perez coefficients A..E for Y, x, y;
     * the zenith values (Y in kcd/m^2, x, y); zenith[k] / F_k(0, theta_s),
     * the factor that turns the Perez function into absolute values; and
     * the sun direction the model uses (sun_dir with its elevation clamped
     * to >= 0, since the model is invalid for a sun below the horizon). */
    gr_real perez[3][5];
    gr_real zenith[3];
    gr_real perez_scale[3];
    gr_vec3 model_sun;
} gr_sky;

/* Sets up *sky from the scene's sky and sun. envmap must be non-NULL for
 * GR_SKY_ENVMAP. GR_OK, or GR_EINVAL with a message. */
GR_API gr_status gr_sky_init(gr_sky *sky, const gr_sky_desc *desc, const gr_sun_desc *sun,
                             const gr_envmap *envmap, gr_error *err);

/* Sky radiance (linear RGB, the scene's unit) arriving from direction d
 * (pointing away from the viewer toward the sky). Below the horizon
 * the analytic sky returns half the radiance of its horizon at the same
 * azimuth (a stand-in for the ground/sea: docs/sky.md); the sun disc itself
 * is not part of the sky. d need not be unit; zero or NaN gives black. */
GR_API gr_vec3 gr_sky_radiance(const gr_sky *sky, gr_vec3 d);

/* The sun as used while rendering. */
typedef struct gr_sun {
    gr_vec3 dir;        /* unit, toward the sun */
    gr_vec3 irradiance; /* normal to the beam, per channel (the paper's L^sun) */
    gr_real cos_radius; /* cos of the angular radius; 1 for a delta sun */
    gr_vec3 radiance;   /* of the disc: irradiance / solid angle; 0 for delta */
} gr_sun;

GR_API void gr_sun_init(gr_sun *sun, const gr_sun_desc *desc);

/* Radiance of the sun disc seen along unit d (0 outside the disc, and always
 * 0 for a delta sun). */
GR_API gr_vec3 gr_sun_radiance(const gr_sun *sun, gr_vec3 d);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_SKY_H */
