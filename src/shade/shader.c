/*
 * shader.c - what a camera ray or a G-buffer sample sees, for every
 * method: occluded reflection of sky and sun, the rock, and the transport's
 * transmitted light where one is set (src/transport/).
 *
 * What it computes (Kakuta et al. eq. 1-3; T L_T from the transport):
 *   water (y = 0, flat, normal +y):  L = R(cos_i) L_R, with R the exact
 *     unpolarised Fresnel reflectance air -> water and L_R the sky and the
 *     sun disc along the mirror direction, or, where an occlusion ray along
 *     the mirror direction hits the cave, the rock's radiance at that hit
 *     (the paper shows black there; a real wall shows its own light).
 *   rock (diffuse, albedo a):  L = a / pi * (E_sun + E_sky + E_ambient):
 *     E_sun = L^sun cos(theta) V(sun) with a shadow ray; E_sky from a
 *     per-vertex precompute (below), interpolated with the hit's
 *     barycentrics; E_ambient the scene's cave.ambient stand-in for the
 *     light the water sends up, which the model does not compute: the
 *     irradiance from a uniform glowing plane below, cave.ambient on a
 *     surface facing down, scaled by the view factor (1 - n.y) / 2.
 *   under the water (y < 0): the transport's light (gr_tr_rock_fn); with
 *     no transport set, none: rock below the waterline is black.
 * Sky irradiance per vertex: E = integral of L_sky V cos over the
 * hemisphere, estimated with GR_SHADER_SKYVIS_RAYS cosine-distributed rays
 * (E ~ pi / n * sum of L_sky over unoccluded rays), stratified on an 8 x 8
 * grid with jitter from a hash of (seed, vertex, ray): the same numbers on
 * every machine and thread count. Both sides of every vertex are
 * precomputed, since a mesh's winding may face either way.
 * Self-intersection policy: secondary rays start at the hit point moved
 * GR_SHADER_EPS along the normal on the side they leave from, with tmin 0.
 * Pixels are areas (render.samples = S): a pixel is the mean of the S x S
 * samples at its sub-cell centres, which are the pixels of the sample grid
 * (an image S times as large, camera fl->sub) with that image's camera
 * rays and random keys; the sum runs in a fixed order and is divided by
 * S * S. At S = 1 a pixel is its one sample, as before.
 * Determinism: every pixel is a pure function of the scene; rows are
 * independent, so any split over threads gives the same bits.
 */
#include "grotto/shade.h"
#include "grotto/optics.h"

#define GR_SHADER_EPS GR_R(1e-3) /* m: offset of secondary ray origins */
#define GR_SHADER_FAR GR_R(1e30) /* "infinite" tmax */

gr_status gr_shader_init(gr_shader *fl, const gr_scene *scene, const gr_mesh *mesh,
                     const gr_bvh *bvh, const gr_sky *sky, int width, int height,
                     gr_vec3 *normals, gr_real *skyvis, gr_error *err)
{
    gr_status st = GR_OK;
    uint32_t i = 0;

    fl->scene = scene;
    fl->mesh = mesh;
    fl->bvh = bvh;
    fl->sky = sky;
    fl->waves = NULL;
    fl->normals = normals;
    fl->skyvis = skyvis;
    fl->waterlight = NULL;
    fl->tr = NULL;
    fl->reference = 0;
    fl->spp = 1;
    fl->aov = GR_AOV_BEAUTY;
    fl->samples = scene->render.samples;
    gr_sun_init(&fl->sun, &scene->sun);
    if (fl->samples < 1 || fl->samples > GR_SAMPLES_MAX) {
        return gr_error_set(err, GR_EINVAL, "render.samples = %d: out of range [1, %d]",
                            fl->samples, GR_SAMPLES_MAX);
    }
    st = gr_camera_init(&fl->cam, &scene->camera, width, height, err);
    if (st != GR_OK) {
        return st;
    }
    if (width > INT_MAX / fl->samples || height > INT_MAX / fl->samples) {
        return gr_error_set(err, GR_ERANGE,
                            "render.samples = %d: the sample grid of a %d x %d image is too large",
                            fl->samples, width, height);
    }
    st = gr_camera_init(&fl->sub, &scene->camera, fl->samples * width, fl->samples * height,
                        err);
    if (st != GR_OK) {
        return st;
    }
    if (mesh->n_verts > 0) {
        gr_mesh_vertex_normals(mesh, normals);
    }
    for (i = 0; i < 6u * mesh->n_verts; i++) {
        skyvis[i] = GR_R(0.0);
    }
    return GR_OK;
}

/* Any two unit vectors t, b with (t, b, n) orthonormal. */
static void basis(gr_vec3 n, gr_vec3 *t, gr_vec3 *b)
{
    gr_vec3 a = (gr_absr(n.x) > GR_R(0.9)) ? gr_v3(0.0f, 1.0f, 0.0f) : gr_v3(1.0f, 0.0f, 0.0f);
    *t = gr_v3_normalize(gr_v3_cross(a, n));
    *b = gr_v3_cross(n, *t);
}

/* The two ray queries, through the BVH or (bvh NULL) the exhaustive
 * loops, which give the same bits. */
static int closest(const gr_shader *fl, const gr_ray *r, gr_hit *h)
{
    if (fl->mesh->n_tris == 0) {
        return 0;
    }
    return (fl->bvh != NULL) ? gr_bvh_intersect(fl->bvh, r, h) : gr_mesh_intersect(fl->mesh, r, h);
}

/* Any rock on the ray from org along dir over [0, tmax]. */
static int occluded_to(const gr_shader *fl, gr_vec3 org, gr_vec3 dir, gr_real tmax)
{
    gr_ray r;
    if (fl->mesh->n_tris == 0) {
        return 0;
    }
    r.org = org;
    r.dir = dir;
    r.tmin = GR_R(0.0);
    r.tmax = tmax;
    return (fl->bvh != NULL) ? gr_bvh_occluded(fl->bvh, &r) : gr_mesh_occluded(fl->mesh, &r);
}

static int occluded(const gr_shader *fl, gr_vec3 org, gr_vec3 dir)
{
    return occluded_to(fl, org, dir, GR_SHADER_FAR);
}

/* The i-th of grid * grid cosine-distributed directions about n (frame
 * t, b) for key: stratified on a grid x grid grid, jittered. */
static gr_vec3 cosine_dir(gr_vec3 n, gr_vec3 t, gr_vec3 b, uint64_t key, int i, int grid)
{
    uint64_t h = gr_hash64(gr_hash64(key) + (uint64_t)i);
    gr_real u1 = (GR_R((i % grid)) + gr_hash_unit(h)) / (gr_real)grid;
    gr_real u2 = (GR_R((i / grid)) + gr_hash_unit(gr_hash64(h))) / (gr_real)grid;
    /* Malley's method: uniform on the disc, projected up to the
     * hemisphere. */
    gr_real r = gr_sqrtf(u1);
    gr_real phi = GR_R(2.0) * GR_PIF * u2;
    gr_real x = r * gr_cosf(phi), y = r * gr_sinf(phi);
    gr_real z = gr_sqrtf(gr_maxr(GR_R(0.0), GR_R(1.0) - u1));
    return gr_v3_add(gr_v3_add(gr_v3_scale(t, x), gr_v3_scale(b, y)), gr_v3_scale(n, z));
}

/* Sky irradiance on the side n of a point p. */
static gr_vec3 sky_irradiance(const gr_shader *fl, gr_vec3 p, gr_vec3 n, uint32_t vertex,
                              uint32_t side)
{
    gr_vec3 t, b, sum = gr_v3(0.0f, 0.0f, 0.0f);
    gr_vec3 org = gr_v3_madd(p, n, GR_SHADER_EPS);
    uint64_t key = ((uint64_t)fl->scene->render.seed << 32) ^ ((uint64_t)vertex << 1) ^ side;
    int i = 0;

    basis(n, &t, &b);
    for (i = 0; i < GR_SHADER_SKYVIS_RAYS; i++) {
        gr_vec3 d = cosine_dir(n, t, b, key, i, 8); /* 8 x 8 == GR_SHADER_SKYVIS_RAYS */
        if (p.y < GR_R(0.0)) {
            /* Under the water: the sky through the surface (only rays
             * toward it carry light in a single-scattering model). */
            gr_vec3 a;
            gr_vec3 e = gr_transport_path(fl->tr, org, d, &a);
            if (e.x > GR_R(0.0) || e.y > GR_R(0.0) || e.z > GR_R(0.0)) {
                sum = gr_v3_add(sum, gr_v3_mul(e, gr_sky_radiance(fl->sky, a)));
            }
        } else if (d.y >= GR_R(0.0) && !occluded(fl, org, d)) {
            /* Above the water only rays that rise see the sky: the others
             * meet the water (gr_shader_prepare_water_range) or rock. */
            sum = gr_v3_add(sum, gr_sky_radiance(fl->sky, d));
        }
    }
    return gr_v3_scale(sum, GR_PIF / (gr_real)GR_SHADER_SKYVIS_RAYS);
}

void gr_shader_prepare_range(gr_shader *fl, uint32_t v0, uint32_t v1)
{
    uint32_t v = 0;
    for (v = v0; v < v1 && v < fl->mesh->n_verts; v++) {
        gr_vec3 p = fl->mesh->verts[v];
        gr_vec3 n = fl->normals[v];
        uint32_t side = 0;
        for (side = 0; side < 2; side++) {
            gr_vec3 e = gr_v3(0.0f, 0.0f, 0.0f);
            /* Under the water without a transport there is no light; the
             * transport brings the sky through the surface. */
            if (p.y >= GR_R(0.0) || fl->tr != NULL) {
                e = sky_irradiance(fl, p, (side == 0) ? n : gr_v3_scale(n, GR_R(-1.0)), v, side);
            }
            fl->skyvis[(6 * v) + (3 * side) + 0] = e.x;
            fl->skyvis[(6 * v) + (3 * side) + 1] = e.y;
            fl->skyvis[(6 * v) + (3 * side) + 2] = e.z;
        }
    }
}

static void px_zero(gr_shader_pixel *o);
static gr_vec3 trace_above_sky(const gr_shader *fl, const gr_ray *ray);
static gr_vec3 rock_below(const void *ctx, gr_vec3 p, const gr_hit *h, gr_vec3 d);

void gr_shader_set_water_light(gr_shader *fl, gr_real *waterlight)
{
    fl->waterlight = waterlight;
}

/* The water's irradiance on the side n of p (above the water), by `one`
 * (the shader without the water's light, so the rock it shows is lit by
 * the sky and the sun only: one bounce, and nothing is read that another
 * vertex is writing):
 *  - the sun's mirror image, exactly: the flat water reflects the sun's
 *    beam into the direction g = (s.x, -s.y, s.z) seen from p, so
 *    E = R(s.y) E_sun max(0, -n.g) where the path p -> water -> sun is
 *    clear (a cosine ray would find the sun's small disc only by chance);
 *  - every cosine ray (g x g of them, by render.rays: grotto/shade.h) that
 *    meets the water unoccluded: what it sees there,
 *    the Fresnel reflection of the sky or the rock (the sun's disc left
 *    out: it is the term above) plus, with a transport, T L_T. */
static gr_vec3 water_irradiance(const gr_shader *one, gr_vec3 p, gr_vec3 n, uint32_t vertex,
                                uint32_t side)
{
    gr_vec3 t, b, sum = gr_v3(0.0f, 0.0f, 0.0f), up = gr_v3(0.0f, 1.0f, 0.0f), glint;
    gr_vec3 org = gr_v3_madd(p, n, GR_SHADER_EPS);
    gr_vec3 s = one->sun.dir, g = gr_v3(s.x, -s.y, s.z);
    uint64_t key = ((uint64_t)one->scene->render.seed << 32) ^ ((uint64_t)vertex << 1) ^ side;
    gr_real eta = one->scene->water.ior;
    int i = 0, grid = 4, nrays = 0;
    /* g x g rays with g = sqrt(M / 12) in [4, GR_SHADER_WATER_GRID] */
    while (grid < GR_SHADER_WATER_GRID && (grid + 1) * (grid + 1) * 12 <= one->scene->render.rays) {
        grid++;
    }
    nrays = grid * grid;
    if (org.y < GR_R(0.0)) {
        return sum; /* at the waterline, pushed under it: no water to see */
    }
    basis(n, &t, &b);
    for (i = 0; i < nrays; i++) {
        gr_vec3 d = cosine_dir(n, t, b, key, i, grid);
        gr_real tw = 0, c = 0;
        gr_vec3 x;
        gr_ray refl;
        gr_shader_pixel o;
        if (!(d.y < GR_R(-1e-4))) {
            continue;
        }
        tw = -org.y / d.y;
        if (occluded_to(one, org, d, tw)) {
            continue;
        }
        x = gr_v3(org.x + (d.x * tw), GR_R(0.0), org.z + (d.z * tw));
        px_zero(&o);
        if (one->tr != NULL) {
            /* The reference's random numbers: keys past every pixel's. */
            uint64_t k = (UINT64_C(1) << 63) | ((uint64_t)vertex << 10) | ((uint64_t)side << 9) |
                         (uint64_t)i;
            if (one->reference) {
                gr_transport_reference(one->tr, one->sky, x, d, one->spp, k, rock_below, one,
                                       &o.w);
            } else {
                gr_transport_pixel(one->tr, x, d, rock_below, one, &o.w);
            }
        }
        c = -d.y;
        refl.org = gr_v3_madd(x, up, GR_SHADER_EPS);
        refl.dir = gr_v3(d.x, -d.y, d.z);
        refl.tmin = GR_R(0.0);
        refl.tmax = GR_SHADER_FAR;
        o.w.refl = gr_v3_scale(trace_above_sky(one, &refl), gr_fresnel_dielectric(c, eta));
        sum = gr_v3_add(sum, gr_v3_add(gr_v3_add(gr_v3_add(o.w.refl, o.w.floor_sun),
                                                 gr_v3_add(o.w.floor_sky, o.w.scat_sun)),
                                       gr_v3_add(gr_v3_add(o.w.scat_sky, o.w.rock_below),
                                                 o.w.multi)));
    }
    sum = gr_v3_scale(sum, GR_PIF / (gr_real)nrays);
    glint = gr_v3(0.0f, 0.0f, 0.0f);
    if (s.y > GR_R(0.0) && gr_v3_dot(n, g) > GR_R(0.0)) {
        gr_real tw = org.y / s.y; /* along g down to the water */
        gr_vec3 x = gr_v3(org.x + (g.x * tw), GR_R(0.0), org.z + (g.z * tw));
        if (!occluded_to(one, org, g, tw) && !occluded(one, gr_v3_madd(x, up, GR_SHADER_EPS), s)) {
            glint = gr_v3_scale(one->sun.irradiance,
                                gr_fresnel_dielectric(s.y, eta) * gr_v3_dot(n, g));
        }
    }
    return gr_v3_add(sum, glint);
}

void gr_shader_prepare_water_range(gr_shader *fl, uint32_t v0, uint32_t v1)
{
    gr_shader one = *fl;
    uint32_t v = 0;
    one.waterlight = NULL;
    for (v = v0; fl->waterlight != NULL && v < v1 && v < fl->mesh->n_verts; v++) {
        gr_vec3 p = fl->mesh->verts[v];
        gr_vec3 n = fl->normals[v];
        uint32_t side = 0;
        for (side = 0; side < 2; side++) {
            gr_vec3 e = gr_v3(0.0f, 0.0f, 0.0f);
            if (p.y >= GR_R(0.0) && fl->tr != NULL) {
                e = water_irradiance(&one, p, (side == 0) ? n : gr_v3_scale(n, GR_R(-1.0)), v,
                                     side);
            }
            fl->waterlight[(6 * v) + (3 * side) + 0] = e.x;
            fl->waterlight[(6 * v) + (3 * side) + 1] = e.y;
            fl->waterlight[(6 * v) + (3 * side) + 2] = e.z;
        }
    }
}

/* Radiance leaving the rock at p on triangle prim (barycentrics u, v of
 * its vertices 1 and 2) toward -d (d the direction it is seen along). */
static gr_vec3 rock_radiance(const gr_shader *fl, gr_vec3 p, uint32_t prim, gr_real u,
                             gr_real v, gr_vec3 d)
{
    const gr_mesh *m = fl->mesh;
    const gr_scene *s = fl->scene;
    uint32_t i0 = m->idx[3 * prim], i1 = m->idx[(3 * prim) + 1];
    uint32_t i2 = m->idx[(3 * prim) + 2];
    gr_real w0 = GR_R(1.0) - u - v;
    gr_vec3 n = gr_v3_add(gr_v3_add(gr_v3_scale(fl->normals[i0], w0), gr_v3_scale(fl->normals[i1], u)),
                          gr_v3_scale(fl->normals[i2], v));
    gr_vec3 e = gr_v3(0.0f, 0.0f, 0.0f);
    gr_real cos_sun = GR_R(0.0);
    uint32_t side = 0;
    int k = 0;

    if (p.y < GR_R(0.0) && fl->tr == NULL) {
        return gr_v3(0.0f, 0.0f, 0.0f);
    }
    /* Shade the side the ray arrives from. An interpolated normal can
     * disagree with that side near silhouettes; the geometric normal
     * decides. */
    {
        gr_vec3 gn = gr_v3_cross(gr_v3_sub(m->verts[i1], m->verts[i0]),
                                 gr_v3_sub(m->verts[i2], m->verts[i0]));
        if (gr_v3_dot(gn, d) > GR_R(0.0)) {
            side = 1;
            gn = gr_v3_scale(gn, GR_R(-1.0));
            n = gr_v3_scale(n, GR_R(-1.0));
        }
        n = gr_v3_normalize(n);
        if (gr_v3_dot(n, gn) <= GR_R(0.0)) {
            n = gr_v3_normalize(gn);
        }
    }
    /* The stand-in for the glow of the water: light from an infinite
     * uniform plane below, whose view factor to a surface with normal n
     * is (1 - n.y) / 2 (1 facing down, 1/2 vertical, 0 facing up). */
    if (p.y >= GR_R(0.0)) {
        e = gr_v3_scale(s->cave.ambient, (GR_R(1.0) - n.y) * GR_R(0.5));
    }
    for (k = 0; k < 3; k++) {
        const gr_real *sv = &fl->skyvis[3 * side];
        gr_real add = (w0 * sv[(6 * i0) + k]) + (u * sv[(6 * i1) + k]) + (v * sv[(6 * i2) + k]);
        if (fl->waterlight != NULL && p.y >= GR_R(0.0)) {
            const gr_real *wl = &fl->waterlight[3 * side];
            add += (w0 * wl[(6 * i0) + k]) + (u * wl[(6 * i1) + k]) + (v * wl[(6 * i2) + k]);
        }
        if (k == 0) {
            e.x += add;
        } else if (k == 1) {
            e.y += add;
        } else {
            e.z += add;
        }
    }
    if (p.y < GR_R(0.0)) {
        e = gr_v3_add(e, gr_transport_sun_irradiance(fl->tr, gr_v3_madd(p, n, GR_SHADER_EPS), n));
        return gr_v3_scale(gr_v3_mul(e, s->cave.albedo), GR_R(1.0) / GR_PIF);
    }
    cos_sun = gr_v3_dot(n, fl->sun.dir);
    if (cos_sun > GR_R(0.0) && !occluded(fl, gr_v3_madd(p, n, GR_SHADER_EPS), fl->sun.dir)) {
        e = gr_v3_madd(e, fl->sun.irradiance, cos_sun);
    }
    return gr_v3_scale(gr_v3_mul(e, s->cave.albedo), GR_R(1.0) / GR_PIF);
}

/* Light arriving along ray from what it meets first: rock, or the sky and
 * the sun disc. Water is not considered (the caller handles the sea).
 * *rock is set to 1 when it met rock. */
static gr_vec3 trace_above(const gr_shader *fl, const gr_ray *ray, int *rock)
{
    gr_hit h;
    if (closest(fl, ray, &h)) {
        *rock = 1;
        return rock_radiance(fl, gr_v3_madd(ray->org, ray->dir, h.t), h.prim, h.u, h.v, ray->dir);
    }
    *rock = 0;
    return gr_v3_add(gr_sky_radiance(fl->sky, ray->dir), gr_sun_radiance(&fl->sun, ray->dir));
}

/* trace_above without the sun's disc (the water's light on the rock takes
 * the sun's reflection exactly instead). */
static gr_vec3 trace_above_sky(const gr_shader *fl, const gr_ray *ray)
{
    gr_hit h;
    if (closest(fl, ray, &h)) {
        return rock_radiance(fl, gr_v3_madd(ray->org, ray->dir, h.t), h.prim, h.u, h.v, ray->dir);
    }
    return gr_sky_radiance(fl->sky, ray->dir);
}

/* Rock met by a refracted view ray under the water (gr_tr_rock_fn). */
static gr_vec3 rock_below(const void *ctx, gr_vec3 p, const gr_hit *h, gr_vec3 d)
{
    return rock_radiance((const gr_shader *)ctx, p, h->prim, h->u, h->v, d);
}

/* What one pixel shows, in parts, before the AOV is chosen. */
typedef gr_shader_pixel px_parts;

static void px_zero(px_parts *o)
{
    gr_vec3 z = gr_v3(0.0f, 0.0f, 0.0f);
    o->w.refl = o->w.floor_sun = o->w.floor_sky = o->w.scat_sun = o->w.scat_sky = z;
    o->w.multi = z;
    o->w.rock_below = z;
    o->rock = o->other = z;
    o->water = 0;
    o->sig = 0u;
}

/* Light the water sends toward -d from p on the surface with unit normal
 * n (pointing up, into the air): R L_R, the Fresnel-weighted reflection
 * of what the mirror direction meets (Kakuta et al. eq. 1-3), plus, with
 * a transport, T L_T through the flat mean surface below p (eq. 4-14).
 * Single reflection only, so two cases need a rule, both continuous in n: a
 * normal seen from behind (cos_i <= 0, the far side of a wave seen at
 * grazing angles) is taken at grazing incidence, and a mirror direction
 * into the water (which would meet the next wave) is mirrored back up
 * about the horizontal. For a flat sea neither happens. key: the pixel,
 * for the reference's random numbers. */
static void water_radiance(const gr_shader *fl, gr_vec3 p, gr_vec3 n, gr_vec3 d, uint64_t key,
                           int with_tr, px_parts *o)
{
    gr_real c = -gr_v3_dot(d, n);
    gr_vec3 r = gr_reflect(d, n), lr;
    gr_ray refl;
    int rock = 0;
    o->water = 1;
    if (fl->tr != NULL && !fl->reference && fl->samples == 1 &&
        fl->scene->render.transmission_tol > GR_R(0.0)) {
        o->sig = gr_transport_sun_signature(fl->tr, gr_v3(p.x, 0.0f, p.z), d);
    }
    if (fl->tr != NULL && with_tr) {
        gr_vec3 x = gr_v3(p.x, 0.0f, p.z);
        if (fl->reference) {
            gr_transport_reference(fl->tr, fl->sky, x, d, fl->spp, key, rock_below, fl, &o->w);
        } else {
            gr_transport_pixel(fl->tr, x, d, rock_below, fl, &o->w);
        }
    }
    if (!(c > GR_R(1e-4))) {
        c = GR_R(1e-4);
    }
    if (r.y < GR_R(0.0)) {
        r.y = -r.y;
    }
    refl.org = gr_v3_madd(p, gr_v3(0.0f, 1.0f, 0.0f), GR_SHADER_EPS);
    refl.dir = r;
    refl.tmin = GR_R(0.0);
    refl.tmax = GR_SHADER_FAR;
    lr = trace_above(fl, &refl, &rock);
    if (rock && fl->scene->render.black_reflection) {
        lr = gr_v3(0.0f, 0.0f, 0.0f); /* the paper: V(x, w_ref) = 0 */
    }
    o->w.refl = gr_v3_scale(lr, gr_fresnel_dielectric(c, fl->scene->water.ior));
}

void gr_shader_set_waves(gr_shader *fl, const gr_waves *waves)
{
    fl->waves = (waves != NULL && gr_waves_model(waves) != GR_WAVES_FLAT) ? waves : NULL;
}

void gr_shader_set_transport(gr_shader *fl, const gr_transport *tr, int reference, int spp)
{
    fl->tr = tr;
    fl->reference = (tr != NULL) && reference;
    fl->spp = (spp > 0) ? spp : 1;
}

static void radiance_parts(const gr_shader *fl, const gr_ray *ray, uint64_t key, int with_tr,
                           px_parts *o)
{
    gr_real t_water = GR_SHADER_FAR;
    gr_hit h;
    int rock = 0;

    px_zero(o);
    /* The camera under the water sees nothing yet. */
    if (!(ray->org.y > GR_R(0.0))) {
        return;
    }
    if (ray->dir.y < GR_R(0.0)) {
        t_water = -ray->org.y / ray->dir.y;
    }
    rock = closest(fl, ray, &h);
    if (rock && h.t <= t_water) {
        o->rock = rock_radiance(fl, gr_v3_madd(ray->org, ray->dir, h.t), h.prim, h.u, h.v, ray->dir);
        return;
    }
    if (t_water < GR_SHADER_FAR) {
        gr_vec3 n = gr_v3(0.0f, 1.0f, 0.0f);
        gr_vec3 p = gr_v3_madd(ray->org, ray->dir, t_water);
        p.y = GR_R(0.0);
        if (fl->waves != NULL) {
            /* The paper's split: the wavy normal for reflection, the mean
             * surface for where the view ray meets the water. */
            gr_waves_sample(fl->waves, p.x, p.z, NULL, &n);
        }
        water_radiance(fl, p, n, gr_v3_normalize(ray->dir), key, with_tr, o);
        return;
    }
    o->other = trace_above(fl, ray, &rock);
    if (rock) {
        o->rock = o->other;
        o->other = gr_v3(0.0f, 0.0f, 0.0f);
    }
}

/* The AOV the context asks for. */
static gr_vec3 pick(const gr_shader *fl, const px_parts *o)
{
    const gr_tr_parts *w = &o->w;
    gr_vec3 tr = gr_v3_add(gr_v3_add(gr_v3_add(w->floor_sun, w->floor_sky),
                                     gr_v3_add(w->scat_sun, w->scat_sky)),
                           gr_v3_add(w->rock_below, w->multi));
    switch (fl->aov) {
    case GR_AOV_REFLECTION:
        return w->refl;
    case GR_AOV_TRANSMISSION:
        return tr;
    case GR_AOV_FLOOR_SUN:
        return w->floor_sun;
    case GR_AOV_FLOOR_SKY:
        return w->floor_sky;
    case GR_AOV_SCATTER_SUN:
        return w->scat_sun;
    case GR_AOV_SCATTER_SKY:
        return w->scat_sky;
    case GR_AOV_ROCK:
        return o->rock;
    case GR_AOV_WATER_MASK:
        return o->water ? gr_v3(1.0f, 1.0f, 1.0f) : gr_v3(0.0f, 0.0f, 0.0f);
    case GR_AOV_TRANS_SUN:
        return gr_v3_add(w->floor_sun, w->scat_sun);
    case GR_AOV_TRANS_SKY:
        return gr_v3_add(w->floor_sky, w->scat_sky);
    case GR_AOV_MULTIPLE:
        return w->multi;
    default:
        return gr_v3_add(gr_v3_add(gr_v3_add(w->refl, tr), o->rock), o->other);
    }
}

gr_vec3 gr_shader_radiance(const gr_shader *fl, const gr_ray *ray)
{
    px_parts o;
    radiance_parts(fl, ray, 0, 1, &o);
    return pick(fl, &o);
}

/* Pixel (x, y) of the image into rows, which holds its rows from y_first. */
static void put_px(gr_image *rows, int x, int y, int y_first, gr_vec3 c)
{
    float *px = &rows->rgb[3 * (((size_t)(y - y_first) * (size_t)rows->width) + (size_t)x)];
    px[0] = c.x;
    px[1] = c.y;
    px[2] = c.z;
}

/* The mean of S x S samples whose sum is sum (S > 1). */
static gr_vec3 mean_of(gr_vec3 sum, int s)
{
    gr_real n = (gr_real)(s * s);
    return gr_v3(sum.x / n, sum.y / n, sum.z / n);
}

/* Sample (x, y) of the sample grid (pixel (x, y) at S = 1) from the
 * G-buffer band gb; row_w samples a row (the key of the random numbers is
 * the sample's index in the grid). */
static GR_INLINE void gb_parts(const gr_shader *fl, const gr_gbuffer *gb, int x, int y,
                               uint64_t row_w, int with_tr, px_parts *o)
{
    size_t k = ((size_t)(y - gb->y0) * (size_t)gb->width) + (size_t)x;
    gr_ray r = gr_camera_ray(&fl->sub, (gr_real)x + GR_R(0.5), (gr_real)y + GR_R(0.5));
    uint64_t key = ((uint64_t)y * row_w) + (uint64_t)x;
    px_zero(o);
    if (gb->what[k] == GR_GB_ROCK && gb->id[k] < fl->mesh->n_tris) {
        o->rock = rock_radiance(fl, gb->pos[k], gb->id[k], gb->u[k], gb->v[k], r.dir);
    } else if (gb->what[k] == GR_GB_WATER && r.org.y > GR_R(0.0)) {
        gr_vec3 n = gb->nrm[k];
        if (gb->flags[k] & GR_GB_BACK) {
            n = gr_v3_scale(n, GR_R(-1.0));
        }
        water_radiance(fl, gb->pos[k], gr_v3_normalize(n), r.dir, key, with_tr, o);
    } else {
        radiance_parts(fl, &r, key, with_tr, o);
    }
}

static GR_INLINE gr_vec3 gb_sample(const gr_shader *fl, const gr_gbuffer *gb, int x, int y,
                                   uint64_t row_w)
{
    px_parts o;
    gb_parts(fl, gb, x, y, row_w, 1, &o);
    return pick(fl, &o);
}

void gr_shader_shade_gbuffer_into(const gr_shader *fl, const gr_gbuffer *gb, gr_image *rows,
                              int y_first)
{
    int x = 0, y = 0, s = fl->samples;
    int y_end = y_first + rows->height; /* rows holds [y_first, y_end) */
    uint64_t row_w = (uint64_t)s * (uint64_t)fl->cam.width;
    if (y_end > fl->cam.height) {
        y_end = fl->cam.height;
    }
    if (s == 1) {
        for (y = (gb->y0 > y_first) ? gb->y0 : y_first; y < gb->y1 && y < y_end; y++) {
            for (x = 0; x < rows->width && x < gb->width; x++) {
                put_px(rows, x, y, y_first, gb_sample(fl, gb, x, y, row_w));
            }
        }
        return;
    }
    /* The pixels whose S sample rows are all in the band. */
    y = (gb->y0 + s - 1) / s;
    for (y = (y > y_first) ? y : y_first; y < gb->y1 / s && y < y_end; y++) {
        for (x = 0; x < rows->width && x < gb->width / s; x++) {
            gr_vec3 sum = gb_sample(fl, gb, s * x, s * y, row_w);
            int i = 0;
            for (i = 1; i < s * s; i++) { /* sub-row i / s, sub-column i % s */
                sum = gr_v3_add(sum, gb_sample(fl, gb, (s * x) + (i % s), (s * y) + (i / s), row_w));
            }
            put_px(rows, x, y, y_first, mean_of(sum, s));
        }
    }
}

/* ---- The transmitted light between neighbours (render.transmission_tol) ----
 *
 * Under the water the light is smooth across the image except where the
 * view ray's end changes (rock against floor, a shadow's edge on the
 * floor, a shaft's edge), so most pixels need not march their own ray. In
 * a run of rows [y0, y1) (a band: the rule starts anew in every band, so
 * its bits do not depend on threads), rows y0, y0 + 4, ... march the
 * pixels at x = 0, 4, 8, ...; a pixel halfway between two marched ones
 * takes their mean when they agree, then the pixels halfway between
 * those, likewise; rows between take the mean of the rows above and
 * below (two rows away, then one) when they agree: bilinear where the
 * light is, the hierarchy of adaptive subdivision. Every other pixel
 * marches its own ray, as do a band's last rows that have none below. Two neighbours
 * agree when every transmitted part (floor sun and sky, scattered sun and
 * sky, rock below, multiple) differs by at most tol times their mean
 * transmitted light, in every channel: an edge between them fails it
 * (docs/transport.md measures what the rule costs and saves). The
 * reflection, the rock and the sky are every pixel's own. */

typedef struct keep_px {
    gr_tr_parts w;
    uint32_t sig; /* its sun signature */
    int ok;       /* the pixel sees the water and w's transmitted parts are set */
} keep_px;

typedef void (*blk_src)(const gr_shader *fl, const void *src, int x, int y, int with_tr,
                        px_parts *o);
typedef void (*blk_emit)(void *dst, int x, int y, const px_parts *o);

#ifndef BLK_STEP
#define BLK_STEP 4 /* computed rows and columns BLK_STEP apart; a power of two */
#endif
#define BLK_LEVELS ((BLK_STEP >= 16) ? 4 : ((BLK_STEP >= 8) ? 3 : ((BLK_STEP >= 4) ? 2 : 1)))

size_t gr_shader_blocks_size(int width)
{
    /* two computed rows and a filled row a level of halving */
    return (width > 0) ? (size_t)(2 + BLK_LEVELS) * (size_t)width * sizeof(keep_px) : 0u;
}

static int part_agree(gr_vec3 a, gr_vec3 b, gr_vec3 lim)
{
    return gr_absr(a.x - b.x) <= lim.x && gr_absr(a.y - b.y) <= lim.y &&
           gr_absr(a.z - b.z) <= lim.z;
}

static gr_vec3 tr_sum(const gr_tr_parts *w)
{
    return gr_v3_add(gr_v3_add(gr_v3_add(w->floor_sun, w->floor_sky), gr_v3_add(w->scat_sun, w->scat_sky)),
                     gr_v3_add(w->rock_below, w->multi));
}

static int tr_agree(const keep_px *a, const keep_px *b, gr_real tol)
{
    gr_vec3 lim;
    if (!a->ok || !b->ok || a->sig != b->sig) {
        return 0;
    }
    lim = gr_v3_scale(gr_v3_add(tr_sum(&a->w), tr_sum(&b->w)), GR_R(0.5) * tol);
    return part_agree(a->w.floor_sun, b->w.floor_sun, lim) &&
           part_agree(a->w.floor_sky, b->w.floor_sky, lim) &&
           part_agree(a->w.scat_sun, b->w.scat_sun, lim) &&
           part_agree(a->w.scat_sky, b->w.scat_sky, lim) &&
           part_agree(a->w.rock_below, b->w.rock_below, lim) && part_agree(a->w.multi, b->w.multi, lim);
}

static gr_vec3 v3_mean(gr_vec3 a, gr_vec3 b) { return gr_v3_scale(gr_v3_add(a, b), GR_R(0.5)); }

/* Pixel (x, y): between neighbours a and b when they agree, else its own
 * march; its transmitted parts kept in *k. */
static void blk_pixel(const gr_shader *fl, blk_src src, const void *sc, blk_emit emit, void *dst,
                      int x, int y, const keep_px *a, const keep_px *b, gr_real tol, keep_px *k)
{
    px_parts o;
    if (a != NULL && b != NULL && tr_agree(a, b, tol)) {
        src(fl, sc, x, y, 0, &o);
        if (o.water && o.sig != a->sig) {
            src(fl, sc, x, y, 1, &o); /* the sun differs in between: its own */
        } else if (o.water) {
            o.w.floor_sun = v3_mean(a->w.floor_sun, b->w.floor_sun);
            o.w.floor_sky = v3_mean(a->w.floor_sky, b->w.floor_sky);
            o.w.scat_sun = v3_mean(a->w.scat_sun, b->w.scat_sun);
            o.w.scat_sky = v3_mean(a->w.scat_sky, b->w.scat_sky);
            o.w.rock_below = v3_mean(a->w.rock_below, b->w.rock_below);
            o.w.multi = v3_mean(a->w.multi, b->w.multi);
        }
    } else {
        src(fl, sc, x, y, 1, &o);
    }
    k->w = o.w;
    k->sig = o.sig;
    k->ok = o.water;
    emit(dst, x, y, &o);
}

/* A row the rule computes: x = 0, 4, 8, ... march; then x = 2 mod 4
 * between x - 2 and x + 2, then odd x between x - 1 and x + 1, each
 * marching its own ray where the two do not agree (or one is missing). */
static void blk_row(const gr_shader *fl, blk_src src, const void *sc, blk_emit emit, void *dst,
                    int w, int y, gr_real tol, keep_px *k)
{
    int x = 0, h = 0;
    for (x = 0; x < w; x += BLK_STEP) {
        blk_pixel(fl, src, sc, emit, dst, x, y, NULL, NULL, tol, &k[x]);
    }
    for (h = BLK_STEP / 2; h >= 1; h /= 2) {
        for (x = h; x < w; x += 2 * h) {
            const keep_px *r = (x + h < w) ? &k[x + h] : NULL;
            blk_pixel(fl, src, sc, emit, dst, x, y, &k[x - h], r, tol, &k[x]);
        }
    }
}

/* Row y between rows a and b (equally far above and below); its values
 * into *m when m is not NULL. */
static void blk_between(const gr_shader *fl, blk_src src, const void *sc, blk_emit emit, void *dst,
                        int w, int y, const keep_px *a, const keep_px *b, gr_real tol, keep_px *m)
{
    int x = 0;
    keep_px t;
    for (x = 0; x < w; x++) {
        blk_pixel(fl, src, sc, emit, dst, x, y, &a[x], &b[x], tol, (m != NULL) ? &m[x] : &t);
    }
}

/* The rows strictly between ya and yb (computed or filled, their values in
 * a and b), halving: the middle row from the two, then each half. mid
 * holds one row a level. */
static void blk_fill(const gr_shader *fl, blk_src src, const void *sc, blk_emit emit, void *dst,
                     int w, int ya, int yb, const keep_px *a, const keep_px *b, gr_real tol,
                     keep_px *mid)
{
    int ym = (ya + yb) / 2;
    if (yb - ya < 2) {
        return;
    }
    blk_between(fl, src, sc, emit, dst, w, ym, a, b, tol, mid);
    blk_fill(fl, src, sc, emit, dst, w, ya, ym, a, mid, tol, mid + w);
    blk_fill(fl, src, sc, emit, dst, w, ym, yb, mid, b, tol, mid + w);
}

/* Rows [y0, y1): rows y0, y0 + BLK_STEP, ... computed (blk_row), the rows
 * between filled by halves (blk_fill); past the last of them, the next
 * row computed is the farthest a power of two away that the band still
 * has, until none is left (a band's last row, with none below, is
 * computed). */
static void blk_rows(const gr_shader *fl, blk_src src, const void *sc, blk_emit emit, void *dst,
                     int w, int y0, int y1, void *keep)
{
    keep_px *a = (keep_px *)keep, *b = a + w, *mid = b + w, *t = NULL;
    gr_real tol = fl->scene->render.transmission_tol;
    int c = y0, h = 0;
    if (y0 >= y1) {
        return;
    }
    blk_row(fl, src, sc, emit, dst, w, y0, tol, a);
    while (c + 1 < y1) {
        for (h = BLK_STEP; c + h >= y1; h /= 2) {
        }
        blk_row(fl, src, sc, emit, dst, w, c + h, tol, b);
        blk_fill(fl, src, sc, emit, dst, w, c, c + h, a, b, tol, mid);
        t = a;
        a = b;
        b = t;
        c += h;
    }
}

static int blocks_on(const gr_shader *fl)
{
    return fl->tr != NULL && !fl->reference && fl->samples == 1 &&
           fl->scene->render.transmission_tol > GR_R(0.0);
}

typedef struct gb_dst {
    const gr_shader *fl;
    gr_image *rows;
    int y_first;
} gb_dst;

static void gb_src(const gr_shader *fl, const void *src, int x, int y, int with_tr, px_parts *o)
{
    gb_parts(fl, (const gr_gbuffer *)src, x, y, (uint64_t)fl->cam.width, with_tr, o);
}

static void gb_emit(void *dst, int x, int y, const px_parts *o)
{
    gb_dst *d = (gb_dst *)dst;
    put_px(d->rows, x, y, d->y_first, pick(d->fl, o));
}

void gr_shader_shade_gbuffer_blocks(const gr_shader *fl, const gr_gbuffer *gb, gr_image *rows,
                                    int y_first, void *keep)
{
    int y_end = y_first + rows->height, y0 = 0, y1 = 0, w = rows->width;
    gb_dst d;
    if (!blocks_on(fl) || keep == NULL) {
        gr_shader_shade_gbuffer_into(fl, gb, rows, y_first);
        return;
    }
    if (y_end > fl->cam.height) {
        y_end = fl->cam.height;
    }
    if (gb->width < w) {
        w = gb->width;
    }
    y0 = (gb->y0 > y_first) ? gb->y0 : y_first;
    y1 = (gb->y1 < y_end) ? gb->y1 : y_end;
    d.fl = fl;
    d.rows = rows;
    d.y_first = y_first;
    blk_rows(fl, gb_src, gb, gb_emit, &d, w, y0, y1, keep);
}

static void rays_src(const gr_shader *fl, const void *src, int x, int y, int with_tr, px_parts *o)
{
    gr_ray r = gr_camera_ray(&fl->sub, (gr_real)x + GR_R(0.5), (gr_real)y + GR_R(0.5));
    (void)src;
    radiance_parts(fl, &r, ((uint64_t)y * (uint64_t)fl->cam.width) + (uint64_t)x, with_tr, o);
}

void gr_shader_render_rows_blocks(const gr_shader *fl, int y0, int y1, gr_image *rows, int y_first,
                                  void *keep)
{
    int y_end = y_first + rows->height, w = rows->width;
    gb_dst d;
    if (!blocks_on(fl) || keep == NULL) {
        gr_shader_render_rows_into(fl, y0, y1, rows, y_first);
        return;
    }
    if (y_end > fl->cam.height) {
        y_end = fl->cam.height;
    }
    if (w > fl->cam.width) {
        w = fl->cam.width;
    }
    d.fl = fl;
    d.rows = rows;
    d.y_first = y_first;
    blk_rows(fl, rays_src, NULL, gb_emit, &d, w, (y0 > y_first) ? y0 : y_first,
             (y1 < y_end) ? y1 : y_end, keep);
}

typedef struct parts_dst {
    gr_shader_pixel *out;
    int width, y0;
} parts_dst;

static void ray_src(const gr_shader *fl, const void *src, int x, int y, int with_tr, px_parts *o)
{
    gr_ray r = gr_camera_ray(&fl->cam, (gr_real)x + GR_R(0.5), (gr_real)y + GR_R(0.5));
    (void)src;
    radiance_parts(fl, &r, ((uint64_t)y * (uint64_t)fl->cam.width) + (uint64_t)x, with_tr, o);
}

static void parts_emit(void *dst, int x, int y, const px_parts *o)
{
    parts_dst *d = (parts_dst *)dst;
    d->out[((size_t)(y - d->y0) * (size_t)d->width) + (size_t)x] = *o;
}

void gr_shader_parts_rows(const gr_shader *fl, int y0, int y1, gr_shader_pixel *out, void *keep)
{
    parts_dst d;
    int x = 0, y = 0;
    d.out = out;
    d.width = fl->cam.width;
    d.y0 = y0;
    if (y1 > fl->cam.height) {
        y1 = fl->cam.height;
    }
    if (!blocks_on(fl) || keep == NULL) {
        for (y = y0; y < y1; y++) {
            for (x = 0; x < fl->cam.width; x++) {
                gr_shader_pixel_parts(fl, x, y, &out[((size_t)(y - y0) * (size_t)d.width) + (size_t)x]);
            }
        }
        return;
    }
    blk_rows(fl, ray_src, NULL, parts_emit, &d, fl->cam.width, y0, y1, keep);
}

void gr_shader_shade_gbuffer(const gr_shader *fl, const gr_gbuffer *gb, gr_image *img)
{
    gr_shader_shade_gbuffer_into(fl, gb, img, 0);
}

void gr_shader_pixel_parts(const gr_shader *fl, int x, int y, gr_shader_pixel *out)
{
    gr_ray r = gr_camera_ray(&fl->cam, (gr_real)x + GR_R(0.5), (gr_real)y + GR_R(0.5));
    radiance_parts(fl, &r, ((uint64_t)y * (uint64_t)fl->cam.width) + (uint64_t)x, 1, out);
}

/* Sample (x, y) of the sample grid along its camera ray; row_w as for
 * gb_sample. */
static GR_INLINE gr_vec3 ray_sample(const gr_shader *fl, int x, int y, uint64_t row_w)
{
    gr_ray r = gr_camera_ray(&fl->sub, (gr_real)x + GR_R(0.5), (gr_real)y + GR_R(0.5));
    px_parts o;
    radiance_parts(fl, &r, ((uint64_t)y * row_w) + (uint64_t)x, 1, &o);
    return pick(fl, &o);
}

void gr_shader_render_rows_into(const gr_shader *fl, int y0, int y1, gr_image *rows, int y_first)
{
    int x = 0, y = 0, s = fl->samples;
    int y_end = y_first + rows->height;
    uint64_t row_w = (uint64_t)s * (uint64_t)fl->cam.width;
    if (y_end > fl->cam.height) {
        y_end = fl->cam.height;
    }
    for (y = (y0 > y_first) ? y0 : y_first; y < y1 && y < y_end; y++) {
        for (x = 0; x < rows->width && x < fl->cam.width; x++) {
            if (s == 1) {
                put_px(rows, x, y, y_first, ray_sample(fl, x, y, row_w));
            } else {
                gr_vec3 sum = ray_sample(fl, s * x, s * y, row_w);
                int i = 0;
                for (i = 1; i < s * s; i++) { /* sub-row i / s, sub-column i % s */
                    sum = gr_v3_add(sum, ray_sample(fl, (s * x) + (i % s), (s * y) + (i / s), row_w));
                }
                put_px(rows, x, y, y_first, mean_of(sum, s));
            }
        }
    }
}

void gr_shader_render_rows(const gr_shader *fl, int y0, int y1, gr_image *img)
{
    gr_shader_render_rows_into(fl, y0, y1, img, 0);
}

static const char *const aov_names[GR_AOV_COUNT] = {
    "beauty",      "reflection",  "transmission", "floor-sun", "floor-sky",
    "scatter-sun", "scatter-sky", "rock",         "water-mask", "transmission-sun",
    "transmission-sky", "multiple"};

const char *gr_aov_name(gr_aov a)
{
    /* unsigned: a negative value wraps past the end, and the test holds
     * where enums are unsigned and short (arm-none-eabi) */
    return ((unsigned)a < (unsigned)GR_AOV_COUNT) ? aov_names[a] : NULL;
}

int gr_aov_from_name(const char *name)
{
    int i = 0;
    for (i = 0; name != NULL && i < GR_AOV_COUNT; i++) {
        const char *a = aov_names[i], *b = name;
        while (*a != '\0' && *a == *b) {
            a++;
            b++;
        }
        if (*a == '\0' && *b == '\0') {
            return i;
        }
    }
    return -1;
}
