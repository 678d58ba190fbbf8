/*
 * transport_int.h - what the files of transport/ share (not installed).
 */
#ifndef GROTTO_TRANSPORT_INT_H
#define GROTTO_TRANSPORT_INT_H

#include "grotto/transport.h"

#include <float.h>

#define GR_TR_EPS GR_R(1e-3) /* m: offset of ray origins off surfaces */
#define GR_TR_FAR FLT_MAX    /* "infinite" tmax, as gr_ray has it */

int gr__tr_occluded(const gr_transport *tr, gr_vec3 org, gr_vec3 dir, gr_real tmax);
int gr__tr_closest(const gr_transport *tr, gr_vec3 org, gr_vec3 dir, gr_real tmax, gr_hit *h);
/* The air direction of the underwater direction w (toward the surface);
 * 0 beyond the critical angle. */
int gr__tr_air_dir(const gr_transport *tr, gr_vec3 w, gr_vec3 *air);
/* The underwater direction (toward the surface) of the air direction a
 * (toward the sky, a.y > 0). */
gr_vec3 gr__tr_water_dir(const gr_transport *tr, gr_vec3 a);
/* The refracted view ray of d at the flat surface: returns 0 if d does
 * not go down; else the underwater direction *wv, the eye-side factor
 * *exit (T, divided by n^2 in the physical form), and the length *len to
 * the floor. */
int gr__tr_view(const gr_transport *tr, gr_vec3 d, gr_vec3 *wv, gr_real *exit, gr_real *len);

void gr__tr_parts_zero(gr_tr_parts *o);
/* The position of precompute item i (a floor point if *is_floor). */
gr_vec3 gr__tr_item_pos(const gr_transport *tr, uint32_t i, int *is_floor);
/* 1 if p is inside the rock: of the six axis rays that meet a triangle,
 * more meet it from behind than from the front (walls.c). */
int gr__tr_inside_rock(const gr_transport *tr, gr_vec3 p);
/* walls.c: the sub-cell masks at a floor cell (ix, iz) and at a volume
 * cell (its lowest node), at the fractions within it; and the linear
 * weights w of the nq corners idx renormalised over those the mask
 * keeps (0: none kept, w unchanged). */
uint8_t gr__tr_wall_fmask(const gr_transport *tr, int ix, int iz, gr_real fx, gr_real fz);
uint8_t gr__tr_wall_vmask(const gr_transport *tr, uint32_t node, gr_real fx, gr_real fz, gr_real fy);
int gr__tr_wall_weights(const gr_transport *tr, const uint32_t *idx, gr_real *w, int nq,
                        uint8_t mask);
/* walls.c: the mask of the corners idx (point indices) that p sees along
 * clear segments (for a sub-cell whose mask is 0). */
uint8_t gr__tr_wall_trace(const gr_transport *tr, gr_vec3 p, const uint32_t *idx, int nq);
/* Node i of n from a to b (the grids' positions). */
static GR_INLINE gr_real gr__tr_lerp(gr_real a, gr_real b, int i, int n)
{
    return a + ((b - a) * (gr_real)i / (gr_real)(n - 1));
}
/* Grid coordinate of v in [a, b] with n nodes: cell index *i and
 * fraction *f, clamped to the grid (beyond the extent the edge's values
 * hold). Every grid of transport/ reads through it. */
static GR_INLINE void gr__tr_cell(gr_real v, gr_real a, gr_real b, int n, int *i, gr_real *f)
{
    gr_real t = (v - a) / (b - a) * (gr_real)(n - 1);
    if (!(t > GR_R(0.0))) {
        t = GR_R(0.0);
    }
    if (t >= (gr_real)(n - 1)) {
        *i = n - 2;
        *f = GR_R(1.0);
        return;
    }
    *i = (int)t;
    *f = t - (gr_real)*i;
}
/* The refracted sun's irradiance after l metres of water, times k (the
 * cosine on the surface, and the visibility): per channel
 * sun_e k exp(-sigma_t l). */
gr_vec3 gr__tr_sun_at(const gr_transport *tr, gr_real l, gr_real k);
/* The air direction (toward the sky) of stratum j of an nt x np split of
 * the upper hemisphere, uniform in cos theta and phi, jittered by the
 * hash h: the precompute's rays and the reference's directions. */
gr_vec3 gr__tr_stratum_dir(int j, int nt, int np, uint64_t h);
/* The air direction toward the point (u, v) of [0, 1)^2 mapped onto the
 * sun's disc, uniform in solid angle: sin(alpha / 2) = sqrt(u) sin(r / 2)
 * from the centre, azimuth 2 pi v. The centre for a delta sun. */
gr_vec3 gr__tr_sun_disc_dir(const gr_transport *tr, gr_real u, gr_real v);
/* Both segments clear from p toward the sun along the air direction a
 * of its disc? 0 if a is not above the horizon. */
int gr__tr_sun_dir_clear(const gr_transport *tr, gr_vec3 p, gr_vec3 a);
/* Fills tr->sun_pat_a and sun_pat_w (after the disc is set up). */
void gr__tr_sun_pattern(gr_transport *tr);
/* One path's estimate of the multiply scattered light at the surface
 * point x against the refracted view direction wv (multiple.c), before
 * the eye-side factor; h keys its random numbers. */
gr_vec3 gr__tr_multi(const gr_transport *tr, const gr_sky *sky, gr_vec3 x, gr_vec3 wv, uint64_t h);

/* The unit geometric normal of triangle prim (the side the cave's winding
 * faces: open space), and whether dir meets it from behind (multiple.c). */
gr_vec3 gr__tr_tri_normal(const gr_transport *tr, uint32_t prim, gr_vec3 dir, int *behind);
/* ms_grid.c: the trilinear stencil of p over the multiple-scattering
 * grid's nodes in the water that p's nearest node sees (indices and
 * weights, up to 8; returns the count). */
int gr__tr_ms_stencil_at(const gr_transport *tr, gr_vec3 p, size_t *nd, gr_real *wt);
/* ms_grid.c: the irradiance at p (under the water) on a surface with
 * unit normal nn facing the water, by the light that has met something
 * (the grid's cubes; the rock the eye sees under the water). */
gr_vec3 gr__tr_ms_irradiance(const gr_transport *tr, gr_vec3 p, gr_vec3 nn);
/* ms_grid.c: the floats of the solver's direction tables (ms_tab). */
size_t gr__tr_ms_tab_floats(void);
/* ms_grid.c: the multiple-scattering grid's views (tr->ms_wv), and the
 * stencil of the view q = n (w_v.x, w_v.z) over them: four indices and
 * weights (bilinear in ring radius and azimuth). */
void gr__tr_ms_views(gr_transport *tr);
void gr__tr_ms_stencil(gr_real qx, gr_real qz, int *vi, gr_real *vw);

#endif
