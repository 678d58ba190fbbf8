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
static gr_vec3 tri_normal(const gr_transport *tr, uint32_t prim, gr_vec3 dir, int *behind)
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
                    nn = tri_normal(tr, hh.prim, dir, &behind);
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

/* ---- the fast path's multiple scattering: photons splatted on a grid ----
 *
 * What the fast path needs of the multiply scattered light is, along the
 * refracted view ray, the light of two or more interactions scattered
 * toward the eye, J(p, w_v) = sigma_s integral L_d(p, w) rho(w . w_v) dw
 * (L_d: radiance that has met the water, the floor or the rock at least
 * once), and at the floor the irradiance E_d of L_d. Both are smooth in p
 * (many scatterings blur them) but for walls, and J is smooth in w_v over
 * the narrow cone of refracted views. They are estimated once per sky and
 * sun on a coarse grid by tracing photons from the sky and the sun into
 * the water (so they go where the light goes: through the cave's openings
 * and nowhere else) and scoring every free flight of light that has met
 * something into the eight nodes about each point of it with trilinear
 * weights (a density estimate with the hat kernel of the grid). The
 * expected track-length estimator: a flight of power Phi from x along d
 * to the boundary at t_b adds Phi sigma_s e^{-sigma_t t} rho(-d . w_v)
 * hat(x + t d) / V dt for every t in [0, t_b], whether or not the photon
 * gets that far (the expectation over its free path), so every flight
 * through a cell scores where a collision estimate scores once per mean
 * free path; a flight ending on the floor adds Phi e^{-sigma_t t_b}
 * hat(P) / A to its floor node. J's dependence on w_v is kept at
 * GR_TR_MS_DIRS views (the centre of the disc of q = n (w_v.x, w_v.z) and
 * 8 azimuths on rings of radius 0.55, 0.85 and 1), read bilinearly in
 * ring radius and azimuth: near the edge (grazing views, most of what a
 * camera near the water sees) J rises steeply, light travelling sideways
 * scattered forward toward the eye, which a linear fit over the disc
 * missed by -24 % (and +19 % looking straight down) in open water.
 * Each photon carries one channel (red, green, blue in turn) and samples
 * with that channel's sigma_t; absorption scales its power; Russian
 * roulette ends it. The photons are split into GR_TR_MS_BATCHES batches
 * of fixed membership, each splatting into its own buffer, summed in
 * batch order: the same bits for any thread count. Nodes inside the rock
 * (most of six axis rays meet a triangle from behind: the cave's
 * triangles face open space) get weight 0 and lend nothing to their
 * neighbours when the pixels read the grid. Photons start on the surface
 * over the grid's extent grown by a margin (light that enters the water
 * beside the grid still scatters into it). */

/* Photons start on the surface over two rectangles about the grid's
 * extent, half of them each: grown by MS_NEAR (where most of the light
 * that reaches the grid enters) and by MS_FAR (blue light in clear water
 * travels a hundred metres and more sideways before it is absorbed: with
 * 60 m the open sea's glow came out 9 % short, with 200 m within 0.2 %),
 * each photon weighed by the mixture's density at its start. */
#define MS_NEAR GR_R(20.0)  /* m */
#define MS_FAR GR_R(200.0)  /* m */

uint32_t gr_transport_ms_points(const gr_transport *tr)
{
    if (tr->ms_j == NULL || tr->ms_done) {
        return 0u;
    }
    return (uint32_t)GR_TR_MS_BATCHES + (uint32_t)(tr->ms_nx * tr->ms_nz * (tr->ms_ny + 1));
}

/* 1 if p is inside the rock: of the six axis rays that meet a triangle,
 * more meet it from behind than from the front. */
static int inside_rock(const gr_transport *tr, gr_vec3 p)
{
    static const gr_real ax[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                     {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
    int k = 0, back = 0, front = 0;
    for (k = 0; k < 6; k++) {
        gr_vec3 d = gr_v3(ax[k][0], ax[k][1], ax[k][2]);
        gr_hit h;
        if (gr__tr_closest(tr, p, d, GR_TR_FAR, &h)) {
            int behind = 0;
            (void)tri_normal(tr, h.prim, d, &behind);
            back += behind;
            front += !behind;
        }
    }
    return back > front;
}

/* The grid coordinate of v in [a, b] with n nodes, or -1 outside. */
static int ms_cell(gr_real v, gr_real a, gr_real b, int n, gr_real *f)
{
    gr_real t = (v - a) / (b - a) * (gr_real)(n - 1);
    int i = 0;
    if (!(t >= GR_R(0.0)) || !(t <= (gr_real)(n - 1))) {
        return -1;
    }
    i = (int)t;
    if (i > n - 2) {
        i = n - 2;
    }
    *f = t - (gr_real)i;
    return i;
}

/* The node volume's share at the grid's faces: half a cell. */
static gr_real ms_span(int i, int n) { return (i == 0 || i == n - 1) ? GR_R(0.5) : GR_R(1.0); }

/* The grid's rings of views: radii on the disc of q = n (w_v.x, w_v.z)
 * (1 = the critical angle: the air's horizon). Cameras near the water
 * look mostly at grazing views, where J rises steeply toward the edge
 * (light travelling sideways, scattered forward toward the eye): the
 * outer rings are closer together. */
static const gr_real ms_ring[GR_TR_MS_RINGS] = {0.55f, 0.85f, 1.0f};
static const gr_real ms_cos[GR_TR_MS_AZ] = {1.0f,  0.70710678f,  0.0f, -0.70710678f,
                                            -1.0f, -0.70710678f, 0.0f, 0.70710678f};
static const gr_real ms_sin[GR_TR_MS_AZ] = {0.0f,  0.70710678f,  1.0f, 0.70710678f,
                                            0.0f,  -0.70710678f, -1.0f, -0.70710678f};

void gr__tr_ms_views(gr_transport *tr)
{
    gr_real s = GR_R(1.0) / tr->ior;
    int r = 0, a = 0;
    tr->ms_wv[0] = gr_v3(0.0f, -1.0f, 0.0f);
    for (r = 0; r < GR_TR_MS_RINGS; r++) {
        for (a = 0; a < GR_TR_MS_AZ; a++) {
            gr_real qx = ms_ring[r] * ms_cos[a], qz = ms_ring[r] * ms_sin[a];
            gr_real q2 = ms_ring[r] * ms_ring[r];
            tr->ms_wv[1 + (r * GR_TR_MS_AZ) + a] =
                gr_v3(qx * s, -gr_sqrtf(gr_maxr(GR_R(0.0), GR_R(1.0) - (q2 * s * s))), qz * s);
        }
    }
}

void gr__tr_ms_stencil(gr_real qx, gr_real qz, int *vi, gr_real *vw)
{
    gr_real q = gr_minr(gr_sqrtf((qx * qx) + (qz * qz)), GR_R(1.0));
    gr_real ph = gr_atan2f(qz, qx), t = 0, f = 0;
    int a = 0, b = 0, r = 0, hi = 1; /* hi: the outer ring's first view */
    if (ph < GR_R(0.0)) {
        ph += GR_R(2.0) * GR_PIF;
    }
    t = ph * ((gr_real)GR_TR_MS_AZ / (GR_R(2.0) * GR_PIF));
    a = (int)t;
    t -= (gr_real)a;
    a %= GR_TR_MS_AZ;
    b = (a + 1) % GR_TR_MS_AZ;
    if (q < ms_ring[0]) {
        /* between the centre (both inner views) and the first ring */
        f = q / ms_ring[0];
        vi[0] = vi[1] = 0;
    } else {
        /* between rings r and r + 1 */
        for (r = 0; r < GR_TR_MS_RINGS - 2 && q > ms_ring[r + 1]; r++) {
        }
        f = gr_clampr((q - ms_ring[r]) / (ms_ring[r + 1] - ms_ring[r]), GR_R(0.0), GR_R(1.0));
        vi[0] = 1 + (r * GR_TR_MS_AZ) + a;
        vi[1] = 1 + (r * GR_TR_MS_AZ) + b;
        hi = 1 + ((r + 1) * GR_TR_MS_AZ);
    }
    vi[2] = hi + a;
    vi[3] = hi + b;
    vw[0] = (GR_R(1.0) - f) * (GR_R(1.0) - t);
    vw[1] = (GR_R(1.0) - f) * t;
    vw[2] = f * (GR_R(1.0) - t);
    vw[3] = f * t;
}

/* The phase function's weight of light going along d toward the eye at
 * each of the grid's views (-wv: the cosine between the propagation
 * directions is d . -wv). */
static void view_weights(const gr_transport *tr, gr_vec3 d, gr_real *rho_v)
{
    int k = 0;
    for (k = 0; k < GR_TR_MS_DIRS; k++) {
        rho_v[k] = gr_transport_phase(tr, -gr_v3_dot(d, tr->ms_wv[k]));
    }
}

/* Splats e times the view weights rho_v of channel ch at p into the eight
 * surrounding nodes of batch buffer acc (hat kernel over node volume). */
static void splat_j(const gr_transport *tr, float *acc, gr_vec3 p, int ch, gr_real e,
                    const gr_real *rho_v)
{
    gr_real fx = 0, fz = 0, fy = 0;
    int ix = ms_cell(p.x, tr->x0, tr->x1, tr->ms_nx, &fx);
    int iz = ms_cell(p.z, tr->z0, tr->z1, tr->ms_nz, &fz);
    int iy = ms_cell(-p.y, GR_R(0.0), tr->depth, tr->ms_ny, &fy);
    int q = 0;
    gr_real hv = ((tr->x1 - tr->x0) / (gr_real)(tr->ms_nx - 1)) *
                 ((tr->z1 - tr->z0) / (gr_real)(tr->ms_nz - 1)) *
                 (tr->depth / (gr_real)(tr->ms_ny - 1));
    size_t plane = (size_t)tr->ms_nx * (size_t)tr->ms_nz;
    if (ix < 0 || iz < 0 || iy < 0) {
        return;
    }
    for (q = 0; q < 8; q++) {
        int dx = q & 1, dz = (q >> 1) & 1, dy = q >> 2;
        int nx = ix + dx, nz = iz + dz, ny = iy + dy;
        gr_real w = (dx ? fx : GR_R(1.0) - fx) * (dz ? fz : GR_R(1.0) - fz) *
                    (dy ? fy : GR_R(1.0) - fy);
        gr_real v = hv * ms_span(nx, tr->ms_nx) * ms_span(nz, tr->ms_nz) * ms_span(ny, tr->ms_ny);
        float *o = &acc[((((size_t)ny * plane) + (size_t)(nz * tr->ms_nx) + (size_t)nx) * 3u +
                         (size_t)ch) *
                        GR_TR_MS_DIRS];
        gr_real ew = e * w / v;
        int k = 0;
        for (k = 0; k < GR_TR_MS_DIRS; k++) {
            o[k] += (float)(ew * rho_v[k]);
        }
    }
}

/* The part [*ta, *tb] of the ray pos + t d (t in [0, tmax]) inside the
 * grid's box; 0 if none. */
static int clip_box(const gr_transport *tr, gr_vec3 pos, gr_vec3 d, gr_real tmax, gr_real *ta,
                    gr_real *tb)
{
    const gr_real lo[3] = {tr->x0, -tr->depth, tr->z0}, hi[3] = {tr->x1, GR_R(0.0), tr->z1};
    const gr_real o[3] = {pos.x, pos.y, pos.z}, v[3] = {d.x, d.y, d.z};
    gr_real a = GR_R(0.0), b = tmax;
    int k = 0;
    for (k = 0; k < 3; k++) {
        if (gr_absr(v[k]) < GR_R(1e-12)) {
            if (o[k] < lo[k] || o[k] > hi[k]) {
                return 0;
            }
        } else {
            gr_real t0 = (lo[k] - o[k]) / v[k], t1 = (hi[k] - o[k]) / v[k];
            if (t0 > t1) {
                gr_real t = t0;
                t0 = t1;
                t1 = t;
            }
            a = gr_maxr(a, t0);
            b = gr_minr(b, t1);
        }
    }
    *ta = a;
    *tb = b;
    return b > a;
}

/* The expected track-length estimate of a free flight from pos along d
 * to the boundary at tb: the light of power phi that has met something
 * scatters sigma_s e^{-sigma_t t} phi dt toward the eye along every
 * stretch dt of the flight, whether or not this photon gets that far
 * (the expectation over its free path), so every flight through the
 * grid scores where a collision estimate scores once per mean free
 * path. Points every MS_STEP or less, stratified by one offset u. */
#define MS_STEP GR_R(0.5) /* m: half the default grid's smallest spacing (x, 1 m) */
static void splat_track(const gr_transport *tr, float *acc, gr_vec3 pos, gr_vec3 d, gr_real tb,
                        int ch, gr_real phi, gr_real ss, gr_real st, gr_real u)
{
    gr_real ta = 0, tc = 0, rho_v[GR_TR_MS_DIRS], dt = 0, e = 0, step = 0;
    int n = 0, i = 0;
    if (!clip_box(tr, pos, d, tb, &ta, &tc)) {
        return;
    }
    n = (int)((tc - ta) / MS_STEP) + 1;
    dt = (tc - ta) / (gr_real)n;
    view_weights(tr, d, rho_v);
    e = phi * ss * dt * gr_expf(-st * (ta + (u * dt)));
    step = gr_expf(-st * dt);
    for (i = 0; i < n; i++) {
        splat_j(tr, acc, gr_v3_madd(pos, d, ta + (((gr_real)i + u) * dt)), ch, e, rho_v);
        e *= step;
    }
}

/* Splats a floor hit at p (power phi of channel ch) into the floor's part
 * of acc (after the nv * 9 floats of J). */
static void splat_floor(const gr_transport *tr, float *acc, gr_vec3 p, int ch, gr_real phi)
{
    gr_real fx = 0, fz = 0;
    int ix = ms_cell(p.x, tr->x0, tr->x1, tr->ms_nx, &fx);
    int iz = ms_cell(p.z, tr->z0, tr->z1, tr->ms_nz, &fz);
    int q = 0;
    gr_real ha = ((tr->x1 - tr->x0) / (gr_real)(tr->ms_nx - 1)) *
                 ((tr->z1 - tr->z0) / (gr_real)(tr->ms_nz - 1));
    float *fl = acc + (size_t)tr->ms_nx * (size_t)tr->ms_nz * (size_t)tr->ms_ny * 3u * GR_TR_MS_DIRS;
    if (ix < 0 || iz < 0) {
        return;
    }
    for (q = 0; q < 4; q++) {
        int dx = q & 1, dz = q >> 1, nx = ix + dx, nz = iz + dz;
        gr_real w = (dx ? fx : GR_R(1.0) - fx) * (dz ? fz : GR_R(1.0) - fz);
        gr_real a = ha * ms_span(nx, tr->ms_nx) * ms_span(nz, tr->ms_nz);
        fl[((size_t)(nz * tr->ms_nx) + (size_t)nx) * 3u + (size_t)ch] += (float)(phi * w / a);
    }
}

static gr_real chv(gr_vec3 v, int c) { return (c == 0) ? v.x : ((c == 1) ? v.y : v.z); }

/* One photon of channel ch: from the surface point pos (y = 0) going
 * along d (down, in the water) with power phi. */
static void photon(const gr_transport *tr, float *acc, gr_vec3 pos, gr_vec3 d, int ch, gr_real phi,
                   uint64_t h)
{
    gr_real st = chv(tr->sigma_t, ch), ss = chv(tr->sigma_s, ch), phi0 = phi;
    gr_real fa = chv(tr->scene->water.floor_albedo, ch), ra = chv(tr->scene->cave.albedo, ch);
    int ev = 0, n = 0;
    for (ev = 0; ev < MS_MAX_EVENTS && phi > GR_R(0.0); ev++) {
        gr_real tb = 0, t = GR_TR_FAR;
        gr_hit hh;
        int kind = boundary(tr, pos, d, &tb, &hh);
        if (n >= 1) {
            /* light that has met something: scored along the whole
             * flight, and at the floor by its expected arrival */
            splat_track(tr, acc, pos, d, tb, ch, phi, ss, st, rnd(h, ev, 9));
            if (kind == 1) {
                splat_floor(tr, acc, gr_v3_madd(pos, d, tb), ch, phi * gr_expf(-st * tb));
            }
        }
        if (st > GR_R(0.0)) {
            t = -gr_logf(GR_R(1.0) - rnd(h, ev, 0)) / st;
        }
        if (t < tb) {
            pos = gr_v3_madd(pos, d, t);
            n++;
            phi *= ss / st;
            d = around(d, gr_phase_hg_sample(rnd(h, ev, 5), tr->g), rnd(h, ev, 6));
        } else {
            gr_vec3 p = gr_v3_madd(pos, d, tb);
            if (kind != 0) {
                gr_vec3 nn = gr_v3(0.0f, 1.0f, 0.0f);
                gr_real alb = fa;
                n++;
                if (kind == 2) {
                    int behind = 0;
                    nn = tri_normal(tr, hh.prim, d, &behind);
                    if (behind) {
                        nn = gr_v3_scale(nn, GR_R(-1.0));
                    }
                    alb = ra;
                }
                p = gr_v3_madd(p, nn, GR_TR_EPS);
                if (!(alb > GR_R(0.0)) || p.y > -GR_TR_EPS) {
                    break;
                }
                phi *= alb;
                d = around(nn, gr_sqrtf(GR_R(1.0) - rnd(h, ev, 5)), rnd(h, ev, 6));
                pos = p;
            } else if (!surface_bounce(tr, p, rnd(h, ev, 7), &pos, &d)) {
                break;
            }
        }
        if (n >= 3) {
            gr_real q = gr_minr(GR_R(1.0), phi / phi0);
            if (!(rnd(h, ev, 8) < q)) {
                break;
            }
            phi /= q;
        }
    }
}

void gr_transport_ms(gr_transport *tr, const gr_sky *sky, uint32_t i0, uint32_t i1)
{
    uint32_t i = 0, n = gr_transport_ms_points(tr);
    uint32_t plane = (uint32_t)(tr->ms_nx * tr->ms_nz), nv = plane * (uint32_t)tr->ms_ny;
    size_t per = (size_t)nv * 3u * GR_TR_MS_DIRS + (size_t)plane * 3u;
    uint64_t key = gr_hash64(((uint64_t)tr->scene->render.seed << 32) ^ 0x6d736e6full);
    gr_real nw = (tr->x1 - tr->x0) + (GR_R(2.0) * MS_NEAR);
    gr_real nh = (tr->z1 - tr->z0) + (GR_R(2.0) * MS_NEAR);
    gr_real fw = (tr->x1 - tr->x0) + (GR_R(2.0) * MS_FAR);
    gr_real fh = (tr->z1 - tr->z0) + (GR_R(2.0) * MS_FAR);
    gr_vec3 esun = gr_v3(0.0f, 0.0f, 0.0f);
    gr_real lsky = 0, lsun = 0, psun = 0;
    if (tr->sun_up) {
        esun = gr_v3_scale(tr->sun.irradiance, tr->sun.dir.y);
    }
    lsky = tr->sky_irr.x + tr->sky_irr.y + tr->sky_irr.z;
    lsun = esun.x + esun.y + esun.z;
    psun = (lsky + lsun > GR_R(0.0)) ? lsun / (lsky + lsun) : GR_R(0.0);
    for (i = i0; i < i1 && i < n; i++) {
        if (i < (uint32_t)GR_TR_MS_BATCHES) {
            /* batch i: photons j = i, i + B, i + 2B, ... */
            float *acc = &tr->ms_acc[(size_t)i * per];
            uint32_t j = 0, np = (uint32_t)tr->ms_photons;
            size_t k = 0;
            for (k = 0; k < per; k++) {
                acc[k] = 0.0f;
            }
            for (j = i; j < np; j += (uint32_t)GR_TR_MS_BATCHES) {
                uint64_t hj = gr_hash64(key + j) << 12;
                int ch = (int)(j % 3u);
                gr_real u = rnd(hj, 254, 0), phi = 0;
                int near = (rnd(hj, 254, 5) < GR_R(0.5));
                gr_real m = near ? MS_NEAR : MS_FAR, ww = near ? nw : fw, hgt = near ? nh : fh;
                gr_vec3 x = gr_v3(tr->x0 - m + (ww * rnd(hj, 254, 1)), GR_R(0.0),
                                  tr->z0 - m + (hgt * rnd(hj, 254, 2)));
                gr_real pdf = GR_R(0.5) / (fw * fh);
                gr_vec3 a, top;
                if (x.x >= tr->x0 - MS_NEAR && x.x <= tr->x1 + MS_NEAR && x.z >= tr->z0 - MS_NEAR &&
                    x.z <= tr->z1 + MS_NEAR) {
                    pdf += GR_R(0.5) / (nw * nh);
                }
                if (u < psun) {
                    /* the sun: power E_sun cos A / (N p_sun) through the
                     * surface, T of it into the water */
                    a = gr__tr_sun_disc_dir(tr, rnd(hj, 254, 3), rnd(hj, 254, 4));
                    phi = chv(esun, ch) / psun;
                } else {
                    /* the sky: cosine-weighted directions, power
                     * pi L(a) A / (N (1 - p_sun)) */
                    gr_real c2 = rnd(hj, 254, 3), ph = GR_R(2.0) * GR_PIF * rnd(hj, 254, 4);
                    gr_real ca = gr_sqrtf(GR_R(1.0) - c2), sa = gr_sqrtf(c2);
                    a = gr_v3(sa * gr_cosf(ph), ca, sa * gr_sinf(ph));
                    phi = GR_PIF * chv(gr_sky_radiance(sky, a), ch) / (GR_R(1.0) - psun);
                }
                if (!(a.y > GR_R(1e-6)) || !(phi > GR_R(0.0))) {
                    continue;
                }
                top = x;
                top.y = GR_TR_EPS;
                if (gr__tr_occluded(tr, top, a, GR_TR_FAR)) {
                    continue;
                }
                /* 3: each channel gets a third of the photons */
                phi *= GR_R(3.0) / ((gr_real)np * pdf);
                phi *= GR_R(1.0) - gr_fresnel_dielectric(a.y, tr->ior);
                {
                    gr_vec3 w = gr__tr_water_dir(tr, a);
                    photon(tr, acc, x, gr_v3_scale(w, GR_R(-1.0)), ch, phi, hj);
                }
            }
        } else {
            /* a node's weight: 0 inside the rock */
            uint32_t m = i - (uint32_t)GR_TR_MS_BATCHES;
            uint32_t r = (m < nv) ? (m % plane) : (m - nv);
            int lev = (m >= nv) ? (tr->ms_ny - 1) : (int)(m / plane);
            int cx = (int)(r % (uint32_t)tr->ms_nx), cz = (int)(r / (uint32_t)tr->ms_nx);
            gr_vec3 p = gr_v3(gr__tr_lerp(tr->x0, tr->x1, cx, tr->ms_nx),
                              -tr->depth * (gr_real)lev / (gr_real)(tr->ms_ny - 1),
                              gr__tr_lerp(tr->z0, tr->z1, cz, tr->ms_nz));
            float w = 1.0f;
            p.y = gr_clampr(p.y, -tr->depth + GR_TR_EPS, -GR_TR_EPS);
            if (tr->mesh != NULL && tr->mesh->n_tris > 0 && inside_rock(tr, p)) {
                w = 0.0f;
            }
            if (m < nv) {
                tr->ms_w[m] = w;
            } else {
                tr->ms_wf[r] = w;
            }
        }
    }
}

void gr_transport_ms_finish(gr_transport *tr)
{
    uint32_t plane = (uint32_t)(tr->ms_nx * tr->ms_nz), nv = plane * (uint32_t)tr->ms_ny;
    size_t nj = (size_t)nv * 3u * GR_TR_MS_DIRS, per = nj + (size_t)plane * 3u, k = 0;
    int b = 0;
    if (tr->ms_j == NULL || tr->ms_done) {
        return;
    }
    for (k = 0; k < per; k++) {
        float s = 0.0f;
        for (b = 0; b < GR_TR_MS_BATCHES; b++) {
            s += tr->ms_acc[((size_t)b * per) + k];
        }
        if (k < nj) {
            tr->ms_j[k] = s;
        } else {
            tr->ms_floor[k - nj] = s;
        }
    }
    tr->ms_done = 1;
}
