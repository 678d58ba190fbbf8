/*
 * gerstner.c - Gerstner (trochoidal) waves: a sum of components, each a
 * circle-orbit wave of wavelength L, amplitude A, steepness Q and phase
 * phi travelling along the unit direction d.
 *
 * Algorithm (Fournier & Reeves 1986; Tessendorf 2001, sec. 3.1): the
 * water particle at rest at x0 = (x, z) sits at
 *   x  = x0 - sum_i Q_i A_i d_i sin(theta_i),
 *   y  =      sum_i     A_i     cos(theta_i),
 *   theta_i = k_i (d_i . x0) - omega_i t + phi_i,
 * with k_i = 2 pi / L_i and deep-water dispersion omega_i^2 = g k_i
 * (g = 9.81 m/s^2). Q = 0 is a sine wave, Q = 1 with k A = 1 a cusp. The
 * derivatives with respect to x0 are written out analytically, so the
 * normal (d/dz0 x d/dx0 of the position) is exact, not a finite difference.
 *
 * Invariants: gr_waves_init has scaled the Q_i so that
 * sum_i Q_i k_i A_i <= GR_WAVES_STEEP_MAX < 1, which keeps the map
 * x0 -> x one-to-one (its Jacobian determinant stays >= (1 - sum)^2 > 0):
 * the surface never loops over itself. The time enters only through the
 * per-component phase phase_t, reduced to [0, 2 pi) in double at update.
 *
 * Determinism: a fixed order of float operations over the components and
 * grotto's gr_sinf/gr_cosf.
 */
#include "water_int.h"

void gr__gerstner_eval(const gr_waves *w, gr_real x, gr_real z, gr_real d[3], gr_real jx[3],
                       gr_real jz[3])
{
    int i = 0;
    gr_real sx = 0.0f, sy = 0.0f, sz = 0.0f;
    gr_real xx = 0.0f, xy = 0.0f, xz = 0.0f; /* d/dx */
    gr_real zx = 0.0f, zy = 0.0f, zz = 0.0f; /* d/dz */
    for (i = 0; i < w->n_waves; i++) {
        const gr__gwave *g = &w->waves[i];
        gr_real th = (g->k * ((g->dx * x) + (g->dz * z))) + g->phase_t;
        gr_real s = gr_sinf(th), c = gr_cosf(th);
        gr_real qs = g->qa * s, qck = (g->qa * g->k) * c, ask = (g->a * g->k) * s;
        sx -= g->dx * qs;
        sy += g->a * c;
        sz -= g->dz * qs;
        /* d(theta)/dx = k dx, d(theta)/dz = k dz */
        xx -= (g->dx * g->dx) * qck;
        xy -= g->dx * ask;
        xz -= (g->dz * g->dx) * qck;
        zx -= (g->dx * g->dz) * qck;
        zy -= g->dz * ask;
        zz -= (g->dz * g->dz) * qck;
    }
    d[0] = sx;
    d[1] = sy;
    d[2] = sz;
    jx[0] = xx;
    jx[1] = xy;
    jx[2] = xz;
    jz[0] = zx;
    jz[1] = zy;
    jz[2] = zz;
}
