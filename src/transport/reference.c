/*
 * reference.c - the ruler: the transmitted light of eq. 4-12 by brute
 * force, for measuring the fast path (never the other way round).
 *
 * The same model as transport.c, integrated without its approximations:
 *   - no SH: the sky integrals of eq. 7 and 11 by stratified Monte Carlo
 *     over the air's hemisphere (spp strata, uniform in solid angle,
 *     jittered), the visibility by a ray (two segments) at every sample;
 *   - no grids: every sample at its own point;
 *   - the scattering integral of eq. 4 by spp stratified distances along
 *     the refracted view ray, each paired with one sky direction; the
 *     pairing is a random cyclic shift of the direction strata, so each
 *     (distance, direction) pair is uniform over the product and the
 *     estimate is unbiased while both marginals stay stratified;
 *   - the phase function evaluated exactly (not truncated to SH);
 *   - the sun: exact visibility at every distance sample.
 * It shares with the fast path the optics (Fresnel, Snell, attenuation,
 * the refracted sun, the phase function: path.c) and the rock's shading,
 * so a difference between the two is the fast path's approximation. As
 * spp grows it converges to the model's exact value (tests/transport).
 * Random numbers: gr_hash64 of (seed, pixel key, sample), so the same
 * bits for any thread count.
 */
#include "transport_int.h"

void gr_transport_reference(const gr_transport *tr, const gr_sky *sky, gr_vec3 x, gr_vec3 d,
                            int spp, uint64_t key, gr_tr_rock_fn rock_fn, const void *rock_ctx,
                            gr_tr_parts *out)
{
    gr_vec3 wv, sun = gr_v3(0.0f, 0.0f, 0.0f), skys = gr_v3(0.0f, 0.0f, 0.0f);
    gr_vec3 att, bottom, sig_t = tr->sigma_t;
    gr_real exit = 0, len = 0, lend = 0, ph_sun = 0, ior2 = tr->ior * tr->ior;
    int nt = 1, np = 0, s = 0, dd = 0, hit = 0;
    uint64_t base = 0, shift = 0;
    gr_hit h;

    gr__tr_parts_zero(out);
    if (spp < 1) {
        spp = 1;
    }
    x.y = GR_R(0.0);
    if (!gr__tr_view(tr, d, &wv, &exit, &len)) {
        return;
    }
    for (dd = 1; (2 * dd * dd) <= spp; dd++) {
        if (spp % dd == 0) {
            nt = dd;
        }
    }
    np = spp / nt;
    base = gr_hash64(gr_hash64(((uint64_t)tr->scene->render.seed << 32) ^ 0x726566ull) ^ key);
    shift = gr_hash64(base ^ 0x5348ull) % (uint64_t)spp;
    hit = gr__tr_closest(tr, x, wv, len, &h);
    lend = hit ? h.t : len;
    ph_sun = gr_transport_phase(tr, gr_v3_dot(tr->sun_w, wv));

    /* Eq. 4's integral: sun (eq. 10) and sky (eq. 11-12) at spp
     * distances. */
    for (s = 0; s < spp; s++) {
        uint64_t hs = gr_hash64(base + (uint64_t)(2 * s));
        gr_real l = (GR_R(s) + gr_hash_unit(hs)) / (gr_real)spp * lend;
        gr_real dl = lend / (gr_real)spp;
        gr_vec3 p = gr_v3_madd(x, wv, l);
        gr_vec3 a_l = gr_v3(gr_expf(-sig_t.x * l), gr_expf(-sig_t.y * l), gr_expf(-sig_t.z * l));
        if (tr->sun_up && gr_transport_sun_visible(tr, p)) {
            gr_real lp = -p.y / tr->sun_w.y;
            gr_vec3 a_p = gr_v3(gr_expf(-sig_t.x * lp), gr_expf(-sig_t.y * lp),
                                gr_expf(-sig_t.z * lp));
            sun = gr_v3_add(sun, gr_v3_scale(gr_v3_mul(a_l, a_p), ph_sun * dl));
        }
        {
            int j = (int)(((uint64_t)s + shift) % (uint64_t)spp);
            gr_vec3 a = gr__tr_stratum_dir(j, nt, np, gr_hash64(base + (uint64_t)(2 * s) + 1u));
            gr_vec3 w = gr__tr_water_dir(tr, a);
            gr_vec3 e = gr_transport_path(tr, p, w, NULL);
            if (e.x > GR_R(0.0) || e.y > GR_R(0.0) || e.z > GR_R(0.0)) {
                /* One direction over the whole hemisphere: 2 pi in the
                 * air's solid angle, times the Jacobian to the water's. */
                gr_real wt = GR_R(2.0) * GR_PIF * a.y / (ior2 * w.y);
                gr_real ph = gr_transport_phase(tr, gr_v3_dot(w, wv));
                gr_vec3 L = gr_v3_mul(e, gr_sky_radiance(sky, a));
                skys = gr_v3_add(skys, gr_v3_scale(gr_v3_mul(a_l, L), wt * ph * dl));
            }
        }
    }
    out->scat_sun = gr_v3_scale(gr_v3_mul(gr_v3_mul(sun, tr->sigma_s), tr->sun_e), exit);
    out->scat_sky = gr_v3_scale(gr_v3_mul(skys, tr->sigma_s), exit);

    att = gr_v3_scale(gr_v3(gr_expf(-sig_t.x * lend), gr_expf(-sig_t.y * lend),
                            gr_expf(-sig_t.z * lend)),
                      exit);
    bottom = gr_v3_madd(x, wv, lend);
    if (hit) {
        if (rock_fn != NULL) {
            out->rock_below = gr_v3_mul(att, rock_fn(rock_ctx, bottom, &h, wv));
        }
        return;
    }
    /* Eq. 7-8 at the floor point itself: spp stratified directions. */
    {
        gr_vec3 fr = gr_v3_scale(tr->scene->water.floor_albedo, GR_R(1.0) / GR_PIF);
        gr_vec3 e_sky = gr_v3(0.0f, 0.0f, 0.0f);
        int j = 0;
        for (j = 0; j < spp; j++) {
            gr_vec3 a = gr__tr_stratum_dir(j, nt, np, gr_hash64(base ^ (0x666c6f6full + (uint64_t)j)));
            gr_vec3 w = gr__tr_water_dir(tr, a);
            gr_vec3 e = gr_transport_path(tr, bottom, w, NULL);
            if (e.x > GR_R(0.0) || e.y > GR_R(0.0) || e.z > GR_R(0.0)) {
                gr_real wt = (GR_R(2.0) * GR_PIF / (gr_real)spp) * a.y / ior2; /* x w.y / w.y */
                e_sky = gr_v3_add(e_sky, gr_v3_scale(gr_v3_mul(e, gr_sky_radiance(sky, a)), wt));
            }
        }
        out->floor_sky = gr_v3_mul(gr_v3_mul(fr, att), e_sky);
        out->floor_sun = gr_v3_mul(gr_v3_mul(fr, att),
                                   gr_transport_sun_irradiance(tr, bottom, gr_v3(0.0f, 1.0f, 0.0f)));
    }
}
