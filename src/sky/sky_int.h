/*
 * sky_int.h - helpers shared by the files of sky/ (not public).
 */
#ifndef GROTTO_SKY_INT_H
#define GROTTO_SKY_INT_H

#include "grotto/sky.h"

/* Fills the analytic-model fields of *sky (perez, zenith, perez_scale,
 * model_sun) for turbidity T (the caller checked 1.7 <= T <= 10) and the
 * unit sun direction already in sky->sun_dir. */
void gr__sky_analytic_init(gr_sky *sky, gr_real turbidity);

/* Preetham clear-sky radiance for unit d, linear sRGB, intensity 1 (the
 * caller scales). Below the horizon: half the horizon value. */
gr_vec3 gr__sky_analytic_radiance(const gr_sky *sky, gr_vec3 d);

#endif /* GROTTO_SKY_INT_H */
