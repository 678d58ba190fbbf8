/*
 * path.c - the pieces of the light path the fast path and the reference
 * integrator share, so that the two differ only in how they integrate:
 * the two-segment visibility of a point under the water, the refraction
 * of a direction out of the water, the attenuated transmitted light, the
 * refracted sun, the phase function.
 *
 * The surface is the flat mean plane y = 0 for transmitted light (the
 * paper's assumption, section 5). A point p under the water sees the sky
 * along an underwater direction w (toward the surface, w.y > 0) through
 * the point P' = p + l w on the surface, l = -p.y / w.y; the light came
 * from the air direction a with a_h = ior w_h (Snell, the horizontal
 * components), which exists only inside the critical cone.
 * Self-intersection policy: the segment under the water starts at p
 * (callers on a surface offset p along its normal first) and ends at P';
 * the segment above starts GR_TR_EPS above P'.
 */
#include "transport_int.h"

#include "grotto/optics.h"

/* The segment [0, tmax] from org along dir; 0 if there is no rock at all. */
static int segment(const gr_transport *tr, gr_vec3 org, gr_vec3 dir, gr_real tmax, gr_ray *r)
{
    if (tr->mesh == NULL || tr->mesh->n_tris == 0) {
        return 0;
    }
    r->org = org;
    r->dir = dir;
    r->tmin = GR_R(0.0);
    r->tmax = tmax;
    return 1;
}

int gr__tr_occluded(const gr_transport *tr, gr_vec3 org, gr_vec3 dir, gr_real tmax)
{
    gr_ray r;
    if (!segment(tr, org, dir, tmax, &r)) {
        return 0;
    }
    return (tr->bvh != NULL) ? gr_bvh_occluded(tr->bvh, &r) : gr_mesh_occluded(tr->mesh, &r);
}

int gr__tr_closest(const gr_transport *tr, gr_vec3 org, gr_vec3 dir, gr_real tmax, gr_hit *h)
{
    gr_ray r;
    if (!segment(tr, org, dir, tmax, &r)) {
        return 0;
    }
    return (tr->bvh != NULL) ? gr_bvh_intersect(tr->bvh, &r, h) : gr_mesh_intersect(tr->mesh, &r, h);
}

int gr__tr_air_dir(const gr_transport *tr, gr_vec3 w, gr_vec3 *air)
{
    gr_real hx = w.x * tr->ior, hz = w.z * tr->ior;
    gr_real h2 = (hx * hx) + (hz * hz);
    if (!(w.y > GR_R(0.0)) || !(h2 < GR_R(1.0))) {
        return 0;
    }
    *air = gr_v3(hx, gr_sqrtf(GR_R(1.0) - h2), hz);
    return 1;
}

gr_vec3 gr__tr_water_dir(const gr_transport *tr, gr_vec3 a)
{
    gr_real hx = a.x / tr->ior, hz = a.z / tr->ior;
    gr_real h2 = (hx * hx) + (hz * hz);
    return gr_v3(hx, gr_sqrtf(gr_maxr(GR_R(0.0), GR_R(1.0) - h2)), hz);
}

/* Both segments clear? (w unit, w.y > 0, air its refraction.) */
static int path_clear(const gr_transport *tr, gr_vec3 p, gr_vec3 w, gr_vec3 air, gr_real *len)
{
    gr_real l = (p.y < GR_R(0.0)) ? (-p.y / w.y) : GR_R(0.0);
    gr_vec3 top = gr_v3_madd(p, w, l);
    *len = l;
    top.y = GR_TR_EPS;
    if (tr->underwater && l > GR_R(0.0) && gr__tr_occluded(tr, p, w, l)) {
        return 0;
    }
    return !gr__tr_occluded(tr, top, air, GR_TR_FAR);
}

gr_vec3 gr_transport_path(const gr_transport *tr, gr_vec3 p, gr_vec3 w, gr_vec3 *air)
{
    gr_vec3 a, e = gr_v3(0.0f, 0.0f, 0.0f);
    gr_real l = 0, t = 0;
    if (!gr__tr_air_dir(tr, w, &a)) {
        return e;
    }
    if (air != NULL) {
        *air = a;
    }
    if (!path_clear(tr, p, w, a, &l)) {
        return e;
    }
    /* Fresnel transmittance at P' (the same both ways: reciprocity), and
     * radiance scaled by n^2 entering the denser medium (physical form). */
    t = GR_R(1.0) - gr_fresnel_dielectric(a.y, tr->ior);
    if (tr->physical) {
        t *= tr->ior * tr->ior;
    }
    e.x = t * gr_expf(-tr->sigma_t.x * l);
    e.y = t * gr_expf(-tr->sigma_t.y * l);
    e.z = t * gr_expf(-tr->sigma_t.z * l);
    return e;
}

gr_vec3 gr__tr_sun_disc_dir(const gr_transport *tr, gr_real u, gr_real v)
{
    /* Half-angle form: 1 - cos(alpha) = 2 sin^2(alpha / 2) keeps its
     * precision for a disc a fraction of a degree wide, where cos(alpha)
     * itself rounds to within an ulp or two of 1. */
    gr_real s = gr_sqrtf(u * tr->sun_s2), c = gr_sqrtf(GR_R(1.0) - (s * s));
    gr_real sa = GR_R(2.0) * s * c, ca = GR_R(1.0) - (GR_R(2.0) * s * s);
    gr_real phi = GR_R(2.0) * GR_PIF * v;
    gr_vec3 a = gr_v3_scale(tr->sun.dir, ca);
    if (!(tr->sun_s2 > GR_R(0.0))) {
        return tr->sun.dir;
    }
    a = gr_v3_madd(a, tr->sun_du, sa * gr_cosf(phi));
    a = gr_v3_madd(a, tr->sun_dv, sa * gr_sinf(phi));
    return gr_v3_normalize(a);
}

int gr__tr_sun_dir_clear(const gr_transport *tr, gr_vec3 p, gr_vec3 a)
{
    gr_real l = 0;
    if (!tr->sun_up || !(a.y > GR_R(1e-6))) {
        return 0;
    }
    if (!(tr->sun_s2 > GR_R(0.0))) {
        return path_clear(tr, p, tr->sun_w, tr->sun.dir, &l);
    }
    return path_clear(tr, p, gr__tr_water_dir(tr, a), a, &l);
}

/* Direction j of the fast path's pattern over the disc: 4 rings of equal
 * area (u at their middles) by 4 azimuths, each ring turned a quarter
 * step from the last; j = 0..3 is the outer ring. Set up once
 * (gr_transport_init), with each direction's refraction. */
void gr__tr_sun_pattern(gr_transport *tr)
{
    int j = 0;
    for (j = 0; j < GR_TR_SUN_DIRS; j++) {
        int ring = 3 - ((j / 4) & 3), k = j & 3;
        gr_real u = (GR_R(ring) + GR_R(0.5)) * GR_R(0.25);
        gr_real v = (GR_R(k) + (GR_R(ring) * GR_R(0.25)) + GR_R(0.125)) * GR_R(0.25);
        tr->sun_pat_a[j] = gr__tr_sun_disc_dir(tr, u, v);
        tr->sun_pat_w[j] = gr__tr_water_dir(tr, tr->sun_pat_a[j]);
    }
}

int gr_transport_sun_dir_visible(const gr_transport *tr, gr_vec3 p, int j)
{
    gr_real l = 0;
    if (!tr->sun_up) {
        return 0;
    }
    if (!(tr->sun_s2 > GR_R(0.0))) {
        return path_clear(tr, p, tr->sun_w, tr->sun.dir, &l);
    }
    j %= GR_TR_SUN_DIRS;
    if (!(tr->sun_pat_a[j].y > GR_R(1e-6))) {
        return 0;
    }
    return path_clear(tr, p, tr->sun_pat_w[j], tr->sun_pat_a[j], &l);
}

gr_real gr_transport_sun_visible(const gr_transport *tr, gr_vec3 p)
{
    int j = 0, n = 0;
    gr_real l = 0;
    if (!tr->sun_up) {
        return GR_R(0.0);
    }
    if (!(tr->sun_s2 > GR_R(0.0))) {
        return path_clear(tr, p, tr->sun_w, tr->sun.dir, &l) ? GR_R(1.0) : GR_R(0.0);
    }
    /* The outer ring first: a point fully lit or fully shadowed (nearly
     * every point) costs four directions; only where they disagree, in a
     * penumbra, are the other twelve traced. */
    for (j = 0; j < 4; j++) {
        n += gr_transport_sun_dir_visible(tr, p, j);
    }
    if (n == 0 || n == 4) {
        return (n == 4) ? GR_R(1.0) : GR_R(0.0);
    }
    for (j = 4; j < GR_TR_SUN_DIRS; j++) {
        n += gr_transport_sun_dir_visible(tr, p, j);
    }
    return (gr_real)n / (gr_real)GR_TR_SUN_DIRS;
}

gr_vec3 gr_transport_sun_irradiance(const gr_transport *tr, gr_vec3 p, gr_vec3 n)
{
    gr_vec3 e = gr_v3(0.0f, 0.0f, 0.0f);
    gr_real c = gr_v3_dot(n, tr->sun_w), l = 0, vis = 0;
    if (!tr->sun_up || !(c > GR_R(0.0))) {
        return e;
    }
    vis = gr_transport_sun_visible(tr, p);
    if (!(vis > GR_R(0.0))) {
        return e;
    }
    l = (p.y < GR_R(0.0)) ? (-p.y / tr->sun_w.y) : GR_R(0.0);
    return gr__tr_sun_at(tr, l, c * vis);
}

gr_vec3 gr__tr_sun_at(const gr_transport *tr, gr_real l, gr_real k)
{
    return gr_v3(tr->sun_e.x * k * gr_expf(-tr->sigma_t.x * l),
                 tr->sun_e.y * k * gr_expf(-tr->sigma_t.y * l),
                 tr->sun_e.z * k * gr_expf(-tr->sigma_t.z * l));
}

gr_real gr_transport_phase(const gr_transport *tr, gr_real cos_theta)
{
    return gr_phase_hg(cos_theta, tr->g);
}

gr_vec3 gr__tr_stratum_dir(int j, int nt, int np, uint64_t h)
{
    gr_real ca = GR_R(1.0) - ((GR_R((j % nt)) + gr_hash_unit(h)) / (gr_real)nt);
    gr_real phi = GR_R(2.0) * GR_PIF * (GR_R((j / nt)) + gr_hash_unit(gr_hash64(h))) / (gr_real)np;
    gr_real sa = gr_sqrtf(gr_maxr(GR_R(0.0), GR_R(1.0) - (ca * ca)));
    return gr_v3(sa * gr_cosf(phi), ca, sa * gr_sinf(phi));
}
