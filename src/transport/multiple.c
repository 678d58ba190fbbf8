/*
 * multiple.c - the reference's multiple scattering (render.scattering =
 * multiple): the light of every path from the sky or the sun to the eye
 * with two or more interactions under the water - scattering events (HG),
 * floor bounces (Lambertian, water.floor_albedo), diffuse bounces off the
 * rock under the water (cave.albedo) - with Fresnel reflection and total
 * internal reflection at the underside of the flat surface in between.
 * Paths with one interaction are the single-scattering parts of
 * reference.c (scattering and floor, sun and sky), so the two add up to
 * the whole transmitted light and neither is counted twice.
 *
 * A path is traced from the eye (the adjoint): down the refracted view
 * ray, then from interaction to interaction. Its free flights are all
 * sampled with the sigma_t of one channel drawn at random for the path
 * (the hero), and each channel is weighed by the mean of the three
 * channels' densities for the whole path (one-sample multiple importance
 * sampling, the balance heuristic), so that red, green and blue share one
 * path with weights bounded by 3; at each interaction from
 * the second on, next-event estimation toward the sky (one air direction,
 * uniform over the hemisphere, refracted and tested along both segments:
 * gr_transport_path) and toward the sun (one direction of its disc)
 * gathers the light arriving there unscattered; the path then goes on by
 * sampling the phase function (or the cosine about the floor's or rock's
 * normal). At the surface from below it is reflected with the Fresnel
 * probability (always beyond the critical angle) and otherwise leaves the
 * water, contributing nothing: the light arriving along that direction is
 * what the previous interaction's next-event estimate already counted.
 * Russian roulette after the third interaction (survival the largest
 * channel of the throughput, at most 1) keeps it unbiased and finite.
 * Every random number is a hash of (path, interaction, dimension).
 */
#include "transport_int.h"

#include "grotto/optics.h"

#define MS_MAX_EVENTS 256 /* a hard stop far beyond what roulette leaves */

static gr_real rnd(uint64_t h, int ev, int dim)
{
    return gr_hash_unit(gr_hash64(h + (((uint64_t)ev << 4) | (uint64_t)dim)));
}

/* A unit vector at cosine mu from axis d, azimuth 2 pi u. */
static gr_vec3 around(gr_vec3 d, gr_real mu, gr_real u)
{
    gr_vec3 a = (gr_absr(d.x) < GR_R(0.9)) ? gr_v3(1.0f, 0.0f, 0.0f) : gr_v3(0.0f, 1.0f, 0.0f);
    gr_vec3 e1 = gr_v3_normalize(gr_v3_cross(a, d)), e2 = gr_v3_cross(d, e1);
    gr_real s = gr_sqrtf(gr_maxr(GR_R(0.0), GR_R(1.0) - (mu * mu)));
    gr_real phi = GR_R(2.0) * GR_PIF * u;
    gr_vec3 v = gr_v3_scale(d, mu);
    v = gr_v3_madd(v, e1, s * gr_cosf(phi));
    return gr_v3_normalize(gr_v3_madd(v, e2, s * gr_sinf(phi)));
}

static gr_vec3 v3_exp(gr_vec3 k, gr_real t)
{
    return gr_v3(gr_expf(-k.x * t), gr_expf(-k.y * t), gr_expf(-k.z * t));
}

/* The sky's light arriving at p along one sampled water direction w,
 * weighed for the solid angle (uniform over the air's hemisphere) and
 * for what p does with it: f(w) = the phase function (scattering) or the
 * cosine to the normal n over pi times the albedo (a surface). */
static gr_vec3 nee_sky(const gr_transport *tr, const gr_sky *sky, gr_vec3 p, gr_vec3 a, gr_real f)
{
    gr_vec3 w = gr__tr_water_dir(tr, a);
    gr_vec3 e = gr_transport_path(tr, p, w, NULL);
    gr_real jac = GR_R(2.0) * GR_PIF * a.y / (tr->ior * tr->ior * w.y);
    if (!(e.x > GR_R(0.0) || e.y > GR_R(0.0) || e.z > GR_R(0.0))) {
        return gr_v3(0.0f, 0.0f, 0.0f);
    }
    return gr_v3_scale(gr_v3_mul(e, gr_sky_radiance(sky, a)), jac * f);
}

/* The sun's light arriving at p along one direction of its disc (u, v),
 * times f for what p does with it. */
static gr_vec3 nee_sun(const gr_transport *tr, gr_vec3 p, gr_real u, gr_real v, gr_real f)
{
    gr_vec3 a = gr__tr_sun_disc_dir(tr, u, v);
    gr_real lp = 0;
    if (!tr->sun_up || !(f > GR_R(0.0)) || !gr__tr_sun_dir_clear(tr, p, a)) {
        return gr_v3(0.0f, 0.0f, 0.0f);
    }
    lp = (p.y < GR_R(0.0)) ? (-p.y / tr->sun_w.y) : GR_R(0.0);
    return gr__tr_sun_at(tr, lp, f);
}

/* Air direction of (u, v), uniform over the upper hemisphere. */
static gr_vec3 hemi(gr_real u, gr_real v)
{
    gr_real ca = GR_R(1.0) - u, sa = gr_sqrtf(gr_maxr(GR_R(0.0), GR_R(1.0) - (ca * ca)));
    gr_real phi = GR_R(2.0) * GR_PIF * v;
    return gr_v3(sa * gr_cosf(phi), ca, sa * gr_sinf(phi));
}

/* f / mean(pd), after rescaling both by the largest pd (a common factor,
 * so the ratio is unchanged) to keep the products in float's range. */
static gr_vec3 balance(gr_vec3 *f, gr_vec3 *pd)
{
    gr_real m = gr_maxr(pd->x, gr_maxr(pd->y, pd->z));
    if (!(m > GR_R(0.0))) {
        return gr_v3(0.0f, 0.0f, 0.0f);
    }
    *f = gr_v3_scale(*f, GR_R(1.0) / m);
    *pd = gr_v3_scale(*pd, GR_R(1.0) / m);
    return gr_v3_scale(*f, GR_R(3.0) / (pd->x + pd->y + pd->z));
}

/* What a path from pos along dir meets first without scattering: the
 * rock (returns 2, *h filled), the floor (1) or the surface (0), at *tb. */
static int boundary(const gr_transport *tr, gr_vec3 pos, gr_vec3 dir, gr_real *tb, gr_hit *h)
{
    int kind = 0;
    if (dir.y < GR_R(0.0)) {
        *tb = (pos.y + tr->depth) / -dir.y;
        kind = 1;
    } else {
        *tb = -pos.y / gr_maxr(dir.y, GR_R(1e-12));
    }
    if (gr__tr_closest(tr, pos, dir, *tb, h)) {
        *tb = h->t;
        kind = 2;
    }
    return kind;
}

/* The unit geometric normal of triangle prim (the side the cave's winding
 * faces: open space), and whether dir meets it from behind. */
gr_vec3 gr__tr_tri_normal(const gr_transport *tr, uint32_t prim, gr_vec3 dir, int *behind)
{
    const uint32_t *ix = &tr->mesh->idx[3u * prim];
    gr_vec3 v0 = tr->mesh->verts[ix[0]];
    gr_vec3 n = gr_v3_normalize(gr_v3_cross(gr_v3_sub(tr->mesh->verts[ix[1]], v0),
                                            gr_v3_sub(tr->mesh->verts[ix[2]], v0)));
    *behind = (gr_v3_dot(n, dir) > GR_R(0.0));
    return n;
}

/* At the surface from below: reflected with the Fresnel probability
 * (always beyond the critical angle; returns 1, pos and dir turned back
 * down) or out of the water (0). */
static int surface_bounce(const gr_transport *tr, gr_vec3 p, gr_real u, gr_vec3 *pos, gr_vec3 *dir)
{
    if (!(u < gr_fresnel_dielectric(dir->y, GR_R(1.0) / tr->ior))) {
        return 0;
    }
    dir->y = -dir->y;
    *pos = p;
    pos->y = -GR_TR_EPS;
    return 1;
}

/* The path from pos along dir after n0 interactions, its throughput f0
 * so far: the light it gathers (next-event estimates from its
 * (n0 + 1)-th interaction on, so that with n0 = 0 only the second and
 * later interactions gather: the first's share is single scattering). */
static gr_vec3 trace(const gr_transport *tr, const gr_sky *sky, gr_vec3 pos, gr_vec3 dir, int n0,
                     gr_vec3 f0, uint64_t h)
{
    /* f: the path's throughput per channel so far without the free
     * flights' densities; pd: the density of its free flights had each
     * channel been the one sampling them all (scaled by a common factor
     * to stay in range); beta = f / mean(pd), the balance heuristic over
     * the channels for the whole path (hero-wavelength style), which
     * bounds the weights by 3 where per-flight weights would compound. */
    gr_vec3 f = f0, pd = gr_v3(1.0f, 1.0f, 1.0f), beta = f;
    gr_vec3 sum = gr_v3(0.0f, 0.0f, 0.0f), sig = tr->sigma_t;
    int hero = (int)(rnd(h, 255, 9) * GR_R(3.0));
    gr_vec3 ra = tr->scene->cave.albedo;
    int ev = 0, n = n0;
    for (ev = 0; ev < MS_MAX_EVENTS; ev++) {
        gr_real tb = 0, t = GR_TR_FAR;
        gr_hit hh;
        int kind = boundary(tr, pos, dir, &tb, &hh), hit = (kind == 2);
        {
            /* the free flight, with the hero channel's sigma_t */
            gr_real sj = (hero == 0) ? sig.x : ((hero == 1) ? sig.y : sig.z);
            if (sj > GR_R(0.0)) {
                t = -gr_logf(GR_R(1.0) - rnd(h, ev, 0)) / sj;
            }
        }
        if (t < tb) {
            /* a scattering event */
            gr_vec3 p = gr_v3_madd(pos, dir, t), tr_t = v3_exp(sig, t);
            /* collision: sigma_s,c e^{-sigma_t,c t} over sigma_t,k e^{-sigma_t,k t} */
            f = gr_v3_mul(f, gr_v3_mul(tr->sigma_s, tr_t));
            pd = gr_v3_mul(pd, gr_v3_mul(sig, tr_t));
            beta = balance(&f, &pd);
            n++;
            if (n >= 2) {
                gr_vec3 a = hemi(rnd(h, ev, 1), rnd(h, ev, 2));
                gr_vec3 w = gr__tr_water_dir(tr, a);
                gr_vec3 l = nee_sky(tr, sky, p, a, gr_transport_phase(tr, gr_v3_dot(w, dir)));
                l = gr_v3_add(l, nee_sun(tr, p, rnd(h, ev, 3), rnd(h, ev, 4),
                                         gr_transport_phase(tr, gr_v3_dot(tr->sun_w, dir))));
                sum = gr_v3_add(sum, gr_v3_mul(beta, l));
            }
            /* the light's propagation -dir turns to -dir_new at cos mu:
             * the path's own direction turns by the same angle */
            dir = around(dir, gr_phase_hg_sample(rnd(h, ev, 5), tr->g), rnd(h, ev, 6));
            pos = p;
        } else {
            gr_vec3 p = gr_v3_madd(pos, dir, tb), tr_b = v3_exp(sig, tb);
            /* passed the whole flight: e^{-sigma_t,c tb} over P_k(pass) */
            f = gr_v3_mul(f, tr_b);
            pd = gr_v3_mul(pd, tr_b);
            beta = balance(&f, &pd);
            if (hit || kind == 1) {
                /* a diffuse surface: the rock (its normal toward the
                 * path) or the floor (up) */
                gr_vec3 nn = gr_v3(0.0f, 1.0f, 0.0f), alb = tr->scene->water.floor_albedo;
                if (hit) {
                    int behind = 0;
                    nn = gr__tr_tri_normal(tr, hh.prim, dir, &behind);
                    if (behind) {
                        nn = gr_v3_scale(nn, GR_R(-1.0));
                    }
                    alb = ra;
                }
                if (!(alb.x > GR_R(0.0) || alb.y > GR_R(0.0) || alb.z > GR_R(0.0))) {
                    break;
                }
                n++;
                p = gr_v3_madd(p, nn, GR_TR_EPS);
                if (p.y > -GR_TR_EPS) {
                    break; /* rock at the waterline: the path has left the water */
                }
                if (n >= 2) {
                    gr_vec3 a = hemi(rnd(h, ev, 1), rnd(h, ev, 2));
                    gr_vec3 w = gr__tr_water_dir(tr, a);
                    gr_real c = gr_v3_dot(w, nn), cs = gr_v3_dot(tr->sun_w, nn);
                    gr_vec3 l = gr_v3(0.0f, 0.0f, 0.0f);
                    if (c > GR_R(0.0)) {
                        l = nee_sky(tr, sky, p, a, c);
                    }
                    l = gr_v3_add(l, nee_sun(tr, p, rnd(h, ev, 3), rnd(h, ev, 4),
                                             gr_maxr(cs, GR_R(0.0))));
                    /* f_r = albedo / pi */
                    gr_vec3 fr = gr_v3_scale(alb, GR_R(1.0) / GR_PIF);
                    sum = gr_v3_add(sum, gr_v3_mul(beta, gr_v3_mul(fr, l)));
                }
                /* cosine-weighted: f_r cos / pdf = albedo */
                f = gr_v3_mul(f, alb);
                beta = balance(&f, &pd);
                {
                    gr_real u = rnd(h, ev, 5);
                    dir = around(nn, gr_sqrtf(GR_R(1.0) - u), rnd(h, ev, 6));
                }
                pos = p;
            } else if (!surface_bounce(tr, p, rnd(h, ev, 7), &pos, &dir)) {
                break; /* out of the water */
            }
        }
        if (n >= 3) {
            gr_real q = gr_minr(GR_R(1.0), gr_maxr(beta.x, gr_maxr(beta.y, beta.z)));
            if (!(rnd(h, ev, 8) < q)) {
                break;
            }
            f = gr_v3_scale(f, GR_R(1.0) / q);
            beta = gr_v3_scale(beta, GR_R(1.0) / q);
        }
    }
    return sum;
}

gr_vec3 gr__tr_multi(const gr_transport *tr, const gr_sky *sky, gr_vec3 x, gr_vec3 wv, uint64_t h)
{
    x.y = GR_R(0.0);
    return trace(tr, sky, x, wv, 0, gr_v3(1.0f, 1.0f, 1.0f), h);
}
