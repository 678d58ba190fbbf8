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
 *     the refracted view ray, each paired with one sky direction and one
 *     direction of the sun's disc (see "Pairing" below);
 *   - the phase function evaluated exactly (not truncated to SH);
 *   - the sun: exact visibility at every sample, over its disc by
 *     stratified directions when sun.angular_radius > 0.
 * It shares with the fast path the optics (Fresnel, Snell, attenuation,
 * the refracted sun, the phase function: path.c) and the rock's shading,
 * so a difference between the two is the fast path's approximation. As
 * spp grows it converges to the model's exact value (tests/transport).
 *
 * Pairing. The scattering estimate is a sum over s of f(l_s, a_pi(s)):
 * distance stratum s with direction stratum pi(s). pi is a pseudo-random
 * permutation of [0, spp) drawn per pixel (a keyed bijection, cycle-
 * walked down to [0, spp)) followed by a uniformly random cyclic shift,
 * so that each pair is uniform over the product of the two domains (the
 * estimate is unbiased) while each marginal stays stratified: Latin
 * hypercube sampling, whose variance is never worse than independent
 * samples' and falls as 1/spp. (A cyclic shift alone ties distance to
 * direction along a fixed diagonal of the strata, so its error does not
 * fall with spp: with g = 0.9 it stayed at 5 % from 64 to 16384 spp.)
 * Random numbers: gr_hash64 of (seed, pixel key, sample), so the same
 * bits for any thread count.
 */
#include "transport_int.h"

/* A pseudo-random permutation of [0, n), keyed by h: rounds of invertible
 * operations on the bits of the next power of two (xor and add of key
 * bits, multiplication by an odd number, xor with a right shift), applied
 * again while the value is >= n (cycle-walking: the walk from i ends at
 * the first value below n, and distinct i end at distinct values). */
static uint32_t permute(uint32_t i, uint32_t n, uint64_t h)
{
    uint32_t mask = n - 1u, k0 = (uint32_t)h, k1 = (uint32_t)(h >> 32);
    int bits = 0, half = 0;
    if (n <= 1u) {
        return 0u;
    }
    mask |= mask >> 1;
    mask |= mask >> 2;
    mask |= mask >> 4;
    mask |= mask >> 8;
    mask |= mask >> 16;
    for (bits = 0; (mask >> bits) != 0u; bits++) {
    }
    half = (bits + 1) / 2;
    do {
        i ^= k0 & mask;
        i = (i * (0x9e3779b1u | (k1 << 1) | 1u)) & mask;
        i ^= i >> half;
        i = (i + k1) & mask;
        i = (i * (0x85ebca6bu | 1u)) & mask;
        i ^= i >> half;
        i = (i * ((k0 >> 3) | 1u)) & mask;
        i ^= i >> (half > 1 ? half - 1 : 1);
    } while (i >= n);
    return i;
}

/* The stratum paired with s: the permutation, then the shift. */
static uint32_t pair(uint32_t s, uint32_t n, uint64_t h)
{
    uint32_t shift = (uint32_t)(gr_hash64(h ^ 0x5348ull) % (uint64_t)n);
    return (permute(s, n, h) + shift) % n;
}

/* Stratum j of an nt x np split of the sun's disc (nt rings of equal
 * area by np azimuths), jittered by h. */
static gr_vec3 disc_stratum(const gr_transport *tr, int j, int nt, int np, uint64_t h)
{
    gr_real u = (GR_R((j % nt)) + gr_hash_unit(h)) / (gr_real)nt;
    gr_real v = (GR_R((j / nt)) + gr_hash_unit(gr_hash64(h))) / (gr_real)np;
    return gr__tr_sun_disc_dir(tr, u, v);
}

void gr_transport_reference(const gr_transport *tr, const gr_sky *sky, gr_vec3 x, gr_vec3 d,
                            int spp, uint64_t key, gr_tr_rock_fn rock_fn, const void *rock_ctx,
                            gr_tr_parts *out)
{
    gr_vec3 wv, sun = gr_v3(0.0f, 0.0f, 0.0f), skys = gr_v3(0.0f, 0.0f, 0.0f);
    gr_vec3 att, bottom, sig_t = tr->sigma_t;
    gr_real exit = 0, len = 0, lend = 0, ph_sun = 0, ior2 = tr->ior * tr->ior;
    int nt = 1, np = 0, s = 0, dd = 0, hit = 0, disc = (tr->sun_s2 > GR_R(0.0));
    uint64_t base = 0, hsky = 0, hsun = 0;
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
    hsky = gr_hash64(base ^ 0x736b79ull);
    hsun = gr_hash64(base ^ 0x73756eull);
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
        if (tr->sun_up) {
            int vis = 0;
            if (disc) {
                int j = (int)pair((uint32_t)s, (uint32_t)spp, hsun);
                gr_vec3 a = disc_stratum(tr, j, nt, np, gr_hash64(hsun + (uint64_t)s));
                vis = gr__tr_sun_dir_clear(tr, p, a);
            } else {
                vis = gr__tr_sun_dir_clear(tr, p, tr->sun.dir);
            }
            if (vis) {
                gr_real lp = -p.y / tr->sun_w.y;
                gr_vec3 a_p = gr_v3(gr_expf(-sig_t.x * lp), gr_expf(-sig_t.y * lp),
                                    gr_expf(-sig_t.z * lp));
                sun = gr_v3_add(sun, gr_v3_scale(gr_v3_mul(a_l, a_p), ph_sun * dl));
            }
        }
        {
            int j = (int)pair((uint32_t)s, (uint32_t)spp, hsky);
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

    if (tr->multiple) {
        /* The light of two or more interactions, by spp paths. */
        gr_vec3 m = gr_v3(0.0f, 0.0f, 0.0f);
        uint64_t hm = gr_hash64(base ^ 0x6d756c74ull);
        for (s = 0; s < spp; s++) {
            m = gr_v3_add(m, gr__tr_multi(tr, sky, x, wv, gr_hash64(hm + (uint64_t)s) << 12));
        }
        out->multi = gr_v3_scale(m, exit / (gr_real)spp);
    }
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
    /* Eq. 7-8 at the floor point itself: spp stratified directions of the
     * sky, and of the sun's disc. */
    {
        gr_vec3 fr = gr_v3_scale(tr->scene->water.floor_albedo, GR_R(1.0) / GR_PIF);
        gr_vec3 e_sky = gr_v3(0.0f, 0.0f, 0.0f);
        gr_real vis = 0;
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
        if (tr->sun_up) {
            if (disc) {
                int n = 0;
                for (j = 0; j < spp; j++) {
                    gr_vec3 a = disc_stratum(tr, j, nt, np, gr_hash64(hsun ^ (0x666cull + (uint64_t)j)));
                    n += gr__tr_sun_dir_clear(tr, bottom, a);
                }
                vis = (gr_real)n / (gr_real)spp;
            } else {
                vis = gr__tr_sun_dir_clear(tr, bottom, tr->sun.dir) ? GR_R(1.0) : GR_R(0.0);
            }
            out->floor_sun = gr_v3_mul(gr_v3_mul(fr, att),
                                       gr__tr_sun_at(tr, tr->depth / tr->sun_w.y, vis * tr->sun_w.y));
        }
    }
}
