/*
 * prepare.c - a prepared gr_renderer into the integers of gr_fx, once.
 *
 * The one file of fixed/ that uses floating point: it reads the float
 * renderer's state and rounds it into the formats of grotto/fixed.h, and
 * tabulates what the float path evaluates by formula per pixel (the sky
 * along a direction, Fresnel, the phase function, the tone curve). The
 * radiance scale rs is chosen here from the brightest value to be stored.
 */
#include "fx_int.h"

#include "grotto/optics.h"
#include "../water/water_int.h" /* the Gerstner components and the calm box */

#include <string.h>

#define SKY_N 64    /* the sky's octahedral table: SKY_N^2 texels */
#define Q16_MAX 32000.0f /* m: positions beyond this do not fit Q16.16 */

static int32_t q16(float v)
{
    float s = v * 65536.0f;
    if (!(s < 2147483520.0f)) {
        return (s > 0.0f) ? 0x7fffffff : ((s != s) ? 0 : -0x7fffffff);
    }
    if (!(s > -2147483520.0f)) {
        return -0x7fffffff;
    }
    return (int32_t)((s >= 0.0f) ? (s + 0.5f) : (s - 0.5f));
}

static uint32_t q30u(float v)
{
    float s = v * 1073741824.0f;
    if (!(s > 0.0f)) {
        return 0;
    }
    if (s >= 4294967040.0f) {
        return 0xffffffffu;
    }
    return (uint32_t)(s + 0.5f);
}

/* v in radiance units, 2^rs: rounded, saturated, negatives to 0. */
static uint32_t rad(float v, int rs)
{
    double s = (double)v;
    int k = 0;
    if (!(s > 0.0)) {
        return 0;
    }
    for (k = 0; k < rs; k++) {
        s *= 2.0;
    }
    if (s >= 4294967295.0) {
        return 0xffffffffu;
    }
    return (uint32_t)(s + 0.5);
}

static float fmax3(gr_vec3 v, float m)
{
    m = (v.x > m) ? v.x : m;
    m = (v.y > m) ? v.y : m;
    return (v.z > m) ? v.z : m;
}

/* The unit direction of octahedral point (x, z) in [-1, 1]^2. */
static gr_vec3 octa_dir(float x, float z)
{
    float ax = (x < 0.0f) ? -x : x, az = (z < 0.0f) ? -z : z, y = 1.0f - ax - az;
    if (y < 0.0f) {
        float nx = 1.0f - az, nz = 1.0f - ax;
        x = (x < 0.0f) ? -nx : nx;
        z = (z < 0.0f) ? -nz : nz;
    }
    return gr_v3_normalize(gr_v3(x, y, z));
}

typedef struct fx_plan {
    size_t o_rtri, o_cam;
    size_t o_sx, o_sy, o_vpos, o_vn, o_idx, o_skyvis, o_water, o_tris, o_nodes, o_sky, o_fres,
        o_phase, o_floor, o_vol, o_table, o_skyw, o_smap, o_sgrid, o_wall, total;
    size_t n_floor, n_vol, n_table, n_wall;
} fx_plan;

static size_t take(size_t *at, size_t bytes)
{
    size_t o = *at;
    *at += (bytes + 15u) & ~(size_t)15u;
    return o;
}

static gr_status check(const gr_renderer *r, gr_error *err)
{
    const gr_scene *s = r->scene;
    uint32_t i = 0;
    if (r == NULL || s == NULL || !r->prepared) {
        return gr_error_set(err, GR_EINVAL, "fixed point: the renderer is not prepared (gr_renderer_prepare)");
    }
    if (s->render.method == GR_METHOD_REFERENCE) {
        return gr_error_set(err, GR_EINVAL,
                            "fixed point: render.method = reference is not rendered in integers (fast or first_light)");
    }
    if (r->has_transport && s->render.multiple) {
        return gr_error_set(err, GR_EINVAL,
                            "fixed point: render.scattering = multiple is not rendered in integers (single)");
    }
    if (r->has_transport && r->tr.sky_wt == NULL) {
        return gr_error_set(err, GR_EINVAL,
                            "fixed point: render.scatter_sky = triple is not rendered in integers (table)");
    }
    if (s->waves.model == GR_WAVES_SPECTRUM) {
        return gr_error_set(err, GR_EINVAL,
                            "fixed point: waves.model = spectrum is not rendered in integers (flat or gerstner)");
    }
    if (r->d.aov == GR_AOV_MULTIPLE) {
        return gr_error_set(err, GR_EINVAL, "fixed point: --aov multiple needs render.scattering = multiple");
    }
    for (i = 0; i < r->mesh.n_verts; i++) {
        gr_vec3 v = r->mesh.verts[i];
        if (!(v.x > -Q16_MAX && v.x < Q16_MAX && v.y > -Q16_MAX && v.y < Q16_MAX && v.z > -Q16_MAX &&
              v.z < Q16_MAX)) {
            return gr_error_set(err, GR_EINVAL,
                                "fixed point: cave vertex %u lies beyond 32 km of the origin (Q16.16 metres)",
                                (unsigned)i);
        }
    }
    {
        gr_vec3 c = r->fl.sub.pos;
        if (!(c.x > -15000.0f && c.x < 15000.0f && c.y < 15000.0f && c.z > -15000.0f && c.z < 15000.0f)) {
            return gr_error_set(err, GR_EINVAL, "fixed point: the camera lies beyond 15 km of the origin");
        }
    }
    return GR_OK;
}

static void plan_of(const gr_renderer *r, fx_plan *p)
{
    size_t at = 0, nv = r->mesh.n_verts, nt = r->mesh.n_tris;
    int nc = r->has_transport ? r->tr.nc : 0;
    memset(p, 0, sizeof *p);
    p->o_sx = take(&at, (size_t)r->fl.sub.width * 4u);
    p->o_sy = take(&at, (size_t)r->fl.sub.height * 4u);
    p->o_vpos = take(&at, nv * 12u);
    p->o_vn = take(&at, nv * 12u);
    p->o_idx = take(&at, nt * 12u);
    p->o_skyvis = take(&at, nv * 24u);
    p->o_water = take(&at, (r->fl.waterlight != NULL) ? nv * 24u : 0u);
    p->o_tris = take(&at, nt * sizeof(gr_fx_tri));
    p->o_rtri = take(&at, nt * sizeof(gr_fx_rtri));
    p->o_cam = take(&at, nv * 12u);
    p->o_nodes = take(&at, ((nt > 0) ? (2u * nt) : 0u) * sizeof(gr_fx_node));
    p->o_sky = take(&at, (size_t)SKY_N * SKY_N * 12u);
    p->o_fres = take(&at, 1025u * 4u);
    p->o_phase = take(&at, 2049u * 4u);
    if (r->has_transport) {
        const gr_transport *tr = &r->tr;
        /* (and the open water's floor point and column past them) */
        p->n_floor = ((size_t)tr->fnx * (size_t)tr->fnz + 1u) * 3u * (size_t)nc;
        p->n_vol = ((size_t)tr->vnx * (size_t)tr->vnz * (size_t)tr->vny + (size_t)tr->vny) * 3u * (size_t)nc;
        p->n_table = (size_t)GR_TR_TABLE * GR_TR_TABLE * 3u * (size_t)nc;
        p->o_floor = take(&at, p->n_floor * 4u);
        p->o_vol = take(&at, p->n_vol * 4u);
        p->o_table = take(&at, p->n_table * 4u);
        p->o_skyw = take(&at, 3u * (size_t)nc * 4u);
        p->o_smap = take(&at, (tr->sun_map != NULL && tr->sun_map_ready)
                                  ? (size_t)GR_TR_SUN_MAP * GR_TR_SUN_MAP * 2u
                                  : 0u);
        p->o_sgrid = take(&at, (tr->sun_v != NULL) ? (size_t)tr->vnx * tr->vnz * tr->vny * 4u : 0u);
        p->n_wall = tr->walls_ready ? ((size_t)tr->fnx * tr->fnz * (1u + GR_TR_WALL_FSUB)) +
                                          ((size_t)tr->vnx * tr->vnz * tr->vny * (1u + GR_TR_WALL_VSUB))
                                    : 0u;
        p->o_wall = take(&at, p->n_wall);
    }
    p->total = at + 16u; /* the block may start unaligned */
}

gr_status gr_fx_size(const gr_renderer *r, size_t *bytes, gr_error *err)
{
    fx_plan p;
    gr_status st = GR_OK;
    if (r == NULL || bytes == NULL) {
        return gr_error_set(err, GR_EINVAL, "fixed point: no renderer");
    }
    st = check(r, err);
    if (st != GR_OK) {
        return st;
    }
    plan_of(r, &p);
    *bytes = p.total;
    return GR_OK;
}

/* A float array as a block: mantissas below 2^24 under one exponent. */
static gr_fx_block block(const float *v, size_t n, int32_t *out)
{
    gr_fx_block b;
    float mx = 0.0f, lim = 8388608.0f; /* 2^23 */
    size_t i = 0;
    int sh = 0;
    for (i = 0; i < n; i++) {
        float a = (v[i] < 0.0f) ? -v[i] : v[i];
        mx = (a > mx) ? a : mx;
    }
    /* the largest sh with mx 2^sh below 2^23 */
    if (mx > 0.0f) {
        while (mx * 2.0f < lim && sh < 60) {
            mx *= 2.0f;
            sh++;
        }
        while (mx >= lim && sh > -60) {
            mx *= 0.5f;
            sh--;
        }
    }
    for (i = 0; i < n; i++) {
        double s = (double)v[i];
        int k = 0;
        for (k = 0; k < sh; k++) {
            s *= 2.0;
        }
        for (k = 0; k > sh; k--) {
            s *= 0.5;
        }
        out[i] = (int32_t)((s >= 0.0) ? (s + 0.5) : (s - 0.5));
    }
    b.m = out;
    b.sh = sh;
    return b;
}

/* The smallest radiance value (units 2^-rs) whose 8-bit output is >= k,
 * for k = 1 .. 255, by bisection on the float tone map: the integer
 * path's 8 bits are the float tone map of its own radiance. */
static void tone_table(int rs, float scale, gr_tone tone, uint64_t *out)
{
    int k = 0;
    double unit = 1.0;
    for (k = 0; k < rs; k++) {
        unit *= 0.5;
    }
    for (k = 1; k <= 255; k++) {
        uint64_t lo = 0, hi = (uint64_t)1 << 62;
        if ((int)gr_tonemap_srgb8_tone((float)((double)hi * unit), scale, tone) < k) {
            out[k - 1] = hi;
            continue;
        }
        while (lo + 1 < hi) {
            uint64_t mid = lo + ((hi - lo) / 2);
            if ((int)gr_tonemap_srgb8_tone((float)((double)mid * unit), scale, tone) >= k) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        out[k - 1] = hi;
    }
}

static void v3q(gr_vec3 v, int32_t *o)
{
    o[0] = q16(v.x);
    o[1] = q16(v.y);
    o[2] = q16(v.z);
}

gr_status gr_fx_init(gr_fx *fx, const gr_renderer *r, float exposure_stops, gr_tone tone, void *mem,
                     size_t size, gr_error *err)
{
    fx_plan p;
    gr_status st = GR_OK;
    unsigned char *base = NULL;
    const gr_scene *s = NULL;
    const gr_shader *fl = NULL;
    float lmax = 0.0f;
    size_t i = 0, nv = 0, nt = 0;
    int k = 0, c = 0;
    int32_t *sx, *sy, *vpos, *vn;
    uint32_t *idx, *skyvis, *water = NULL, *sky, *fres, *phs;
    gr_fx_tri *tris;
    gr_fx_node *nodes;

    if (fx == NULL || mem == NULL) {
        return gr_error_set(err, GR_EINVAL, "fixed point: no state or memory given");
    }
    st = gr_fx_size(r, &i, err);
    if (st != GR_OK) {
        return st;
    }
    if (size < i) {
        return gr_error_set(err, GR_EINVAL, "fixed point: %zu bytes given, %zu needed", size, i);
    }
    plan_of(r, &p);
    memset(fx, 0, sizeof *fx);
    base = (unsigned char *)mem + ((16u - ((size_t)mem & 15u)) & 15u);
    s = r->scene;
    fl = &r->fl;
    nv = r->mesh.n_verts;
    nt = r->mesh.n_tris;

    /* the radiance scale: the brightest stored value below 2^30 */
    for (i = 0; i < 6 * nv; i++) {
        lmax = (fl->skyvis[i] > lmax) ? fl->skyvis[i] : lmax;
        if (fl->waterlight != NULL) {
            lmax = (fl->waterlight[i] > lmax) ? fl->waterlight[i] : lmax;
        }
    }
    lmax = fmax3(fl->sun.irradiance, lmax);
    lmax = fmax3(s->cave.ambient, lmax);
    if (r->has_transport) {
        lmax = fmax3(r->tr.sun_e, lmax);
    }
    for (k = 0; k < SKY_N * SKY_N; k++) {
        gr_vec3 d = octa_dir((((float)(k % SKY_N) + 0.5f) * 2.0f / (float)SKY_N) - 1.0f,
                             (((float)(k / SKY_N) + 0.5f) * 2.0f / (float)SKY_N) - 1.0f);
        lmax = fmax3(gr_sky_radiance(&r->sky, d), lmax);
    }
    fx->rs = 24;
    if (lmax > 0.0f) {
        float m = lmax;
        fx->rs = 30;
        while (m >= 1.0f && fx->rs > 0) {
            m *= 0.5f;
            fx->rs--;
        }
        while (m < 0.5f && fx->rs < 40) {
            m *= 2.0f;
            fx->rs++;
        }
        if (fx->rs > 31) {
            fx->rs = 31;
        }
    }

    /* the camera of the sample grid (gr_camera_ray's slopes) */
    fx->width = fl->cam.width;
    fx->height = fl->cam.height;
    fx->samples = fl->samples;
    fx->sub_w = fl->sub.width;
    fx->sub_h = fl->sub.height;
    {
        /* a slope of 1 across is (w / 2) / (aspect tan(vfov / 2)) pixels */
        double kx = (double)fl->sub.width * 0.5 / ((double)fl->sub.aspect * (double)fl->sub.tan_half_h);
        double ky = (double)fl->sub.height * 0.5 / (double)fl->sub.tan_half_h;
        fx->kx8 = (int64_t)((kx * 256.0) + 0.5);
        fx->ky8 = (int64_t)((ky * 256.0) + 0.5);
    }
    fx->aov = r->d.aov;
    sx = (int32_t *)(void *)(base + p.o_sx);
    sy = (int32_t *)(void *)(base + p.o_sy);
    for (k = 0; k < fl->sub.width; k++) {
        float px = (float)k + 0.5f;
        sx[k] = q16(((2.0f * px / (float)fl->sub.width) - 1.0f) * fl->sub.aspect * fl->sub.tan_half_h);
    }
    for (k = 0; k < fl->sub.height; k++) {
        float py = (float)k + 0.5f;
        sy[k] = q16((1.0f - (2.0f * py / (float)fl->sub.height)) * fl->sub.tan_half_h);
    }
    fx->sx = sx;
    fx->sy = sy;
    v3q(fl->sub.pos, fx->cam_pos);
    v3q(fl->sub.fwd, fx->cam_fwd);
    v3q(fl->sub.right, fx->cam_right);
    v3q(fl->sub.up, fx->cam_up);

    /* the cave: vertices first, so that the triangles' edges are exact
     * differences of the same integers (neighbours share them) */
    vpos = (int32_t *)(void *)(base + p.o_vpos);
    vn = (int32_t *)(void *)(base + p.o_vn);
    idx = (uint32_t *)(void *)(base + p.o_idx);
    skyvis = (uint32_t *)(void *)(base + p.o_skyvis);
    for (i = 0; i < nv; i++) {
        v3q(r->mesh.verts[i], &vpos[3 * i]);
        v3q(fl->normals[i], &vn[3 * i]);
    }
    for (i = 0; i < 3 * nt; i++) {
        idx[i] = r->mesh.idx[i];
    }
    for (i = 0; i < 6 * nv; i++) {
        skyvis[i] = rad(fl->skyvis[i], fx->rs);
    }
    if (fl->waterlight != NULL) {
        water = (uint32_t *)(void *)(base + p.o_water);
        for (i = 0; i < 6 * nv; i++) {
            water[i] = rad(fl->waterlight[i], fx->rs);
        }
    }
    fx->vpos = vpos;
    fx->vnormal = vn;
    fx->idx = idx;
    fx->n_verts = (uint32_t)nv;
    fx->skyvis = skyvis;
    fx->waterlight = water;
    tris = (gr_fx_tri *)(void *)(base + p.o_tris);
    nodes = (gr_fx_node *)(void *)(base + p.o_nodes);
    for (i = 0; i < nt; i++) {
        const uint32_t *t = &idx[3 * i];
        for (k = 0; k < 3; k++) {
            tris[i].v0[k] = vpos[(3 * t[0]) + k];
            tris[i].e1[k] = vpos[(3 * t[1]) + k] - vpos[(3 * t[0]) + k];
            tris[i].e2[k] = vpos[(3 * t[2]) + k] - vpos[(3 * t[0]) + k];
        }
        tris[i].prim = (uint32_t)i;
    }
    fx->bvh.tris = tris;
    fx->bvh.nodes = nodes;
    fx->bvh.n_tris = (uint32_t)nt;
    fx->bvh.n_nodes = gr__fx_bvh_build(tris, (uint32_t)nt, nodes, NULL);
    {
        gr_fx_rtri *rt = (gr_fx_rtri *)(void *)(base + p.o_rtri);
        int ok = gr__fx_raster_setup(fx, (int32_t *)(void *)(base + p.o_cam), rt);
        fx->rtri = rt;
        fx->raster = ok && r->d.primary == GR_PRIMARY_RASTER && nt > 0;
    }
    for (c = 0; c < 3; c++) {
        float a = (c == 0) ? s->cave.albedo.x : ((c == 1) ? s->cave.albedo.y : s->cave.albedo.z);
        float am = (c == 0) ? s->cave.ambient.x : ((c == 1) ? s->cave.ambient.y : s->cave.ambient.z);
        fx->albedo_pi[c] = q16(a / GR_PIF);
        fx->ambient[c] = rad(am, fx->rs);
    }

    /* the sky, the sun, Fresnel */
    sky = (uint32_t *)(void *)(base + p.o_sky);
    for (k = 0; k < SKY_N * SKY_N; k++) {
        gr_vec3 d = octa_dir((((float)(k % SKY_N) + 0.5f) * 2.0f / (float)SKY_N) - 1.0f,
                             (((float)(k / SKY_N) + 0.5f) * 2.0f / (float)SKY_N) - 1.0f);
        gr_vec3 l = gr_sky_radiance(&r->sky, d);
        sky[3 * k] = rad(l.x, fx->rs);
        sky[(3 * k) + 1] = rad(l.y, fx->rs);
        sky[(3 * k) + 2] = rad(l.z, fx->rs);
    }
    fx->sky_n = SKY_N;
    fx->sky = sky;
    v3q(fl->sun.dir, fx->sun_dir);
    fx->sun_cos_r = (fl->sun.cos_radius < 1.0f) ? q30u(fl->sun.cos_radius) : FX_ONE30;
    fx->sun_rad[0] = rad(fl->sun.radiance.x, fx->rs);
    fx->sun_rad[1] = rad(fl->sun.radiance.y, fx->rs);
    fx->sun_rad[2] = rad(fl->sun.radiance.z, fx->rs);
    fx->sun_irr[0] = rad(fl->sun.irradiance.x, fx->rs);
    fx->sun_irr[1] = rad(fl->sun.irradiance.y, fx->rs);
    fx->sun_irr[2] = rad(fl->sun.irradiance.z, fx->rs);
    fres = (uint32_t *)(void *)(base + p.o_fres);
    for (k = 0; k <= 1024; k++) {
        fres[k] = q30u(gr_fresnel_dielectric((float)k / 1024.0f, s->water.ior));
    }
    fx->fresnel = fres;
    fx->black_reflection = s->render.black_reflection;
    fx->calm = FX_ONE;
    if (r->waves != NULL && s->waves.model == GR_WAVES_GERSTNER) {
        const gr_waves *w = r->waves;
        const double turn = 4294967296.0 / 6.283185307179586;
        fx->n_waves = w->n_waves;
        for (k = 0; k < w->n_waves; k++) {
            const gr__gwave *g = &w->waves[k];
            gr_fx_wave *o = &fx->waves[k];
            double ph = g->phase0 / 6.283185307179586;
            ph -= (double)(int64_t)ph;
            ph = (ph < 0.0) ? ph + 1.0 : ph;
            o->kt = (int64_t)(((double)g->k * turn) + 0.5);
            o->om = (int64_t)((g->omega * turn) + 0.5);
            o->ph0 = (uint32_t)(uint64_t)((ph * 4294967296.0) + 0.5);
            o->ph = o->ph0;
            o->dx = q16(g->dx);
            o->dz = q16(g->dz);
            o->a = q16(g->a);
            o->qa = q16(g->qa);
            o->ak = q16(g->a * g->k);
            o->qak = q16(g->qa * g->k);
        }
        fx->calm = (w->calm < 1.0f) ? q16(w->calm) : FX_ONE;
        fx->bx0 = q16(w->bx0);
        fx->bz0 = q16(w->bz0);
        fx->bx1 = q16(w->bx1);
        fx->bz1 = q16(w->bz1);
        fx->blend = q16(w->blend);
    }

    /* the transport */
    phs = (uint32_t *)(void *)(base + p.o_phase);
    fx->phase = phs;
    fx->has_tr = r->has_transport && !fl->reference && fl->tr != NULL;
    if (fx->has_tr) {
        const gr_transport *tr = &r->tr;
        gr_vec3 sig_t = tr->sigma_t, sig_s = tr->sigma_s, vr = tr->vol_rate;
        gr_vec3 fa = gr_v3_scale(s->water.floor_albedo, 1.0f / GR_PIF);
        float tf[3 * GR_TR_MAX_COEFFS];
        for (k = 0; k <= 2048; k++) {
            phs[k] = (uint32_t)q16(gr_transport_phase(tr, ((float)k / 1024.0f) - 1.0f));
        }
        fx->physical = tr->physical;
        fx->underwater = tr->underwater;
        fx->steps = s->render.steps;
        fx->nc = tr->nc;
        fx->ior = q16(tr->ior);
        fx->inv_ior = q16(1.0f / tr->ior);
        fx->depth = q16(tr->depth);
        v3q(sig_t, fx->sigma_t);
        v3q(sig_s, fx->sigma_s);
        v3q(vr, fx->vol_rate);
        v3q(fa, fx->floor_fr);
        fx->x0 = q16(tr->x0);
        fx->z0 = q16(tr->z0);
        fx->x1 = q16(tr->x1);
        fx->z1 = q16(tr->z1);
        fx->fnx = tr->fnx;
        fx->fnz = tr->fnz;
        fx->vnx = tr->vnx;
        fx->vnz = tr->vnz;
        fx->vny = tr->vny;
        fx->fsx = q16((float)(tr->fnx - 1) / (tr->x1 - tr->x0));
        fx->fsz = q16((float)(tr->fnz - 1) / (tr->z1 - tr->z0));
        fx->vsx = q16((float)(tr->vnx - 1) / (tr->x1 - tr->x0));
        fx->vsz = q16((float)(tr->vnz - 1) / (tr->z1 - tr->z0));
        fx->vsy = q16((float)(tr->vny - 1) / tr->depth);
        fx->floor_e = block(tr->floor_e, p.n_floor, (int32_t *)(void *)(base + p.o_floor));
        fx->vol_e = block(tr->vol_e, p.n_vol, (int32_t *)(void *)(base + p.o_vol));
        fx->open_ready = tr->open_ready;
        fx->open_inv = tr->open_ready ? q16(1.0f / tr->open_blend) : 0;
        fx->wall_node = fx->wall_fsub = fx->wall_vsub = NULL;
        if (p.n_wall > 0) {
            /* the three arrays are one run of bytes in the transport */
            uint8_t *w = base + p.o_wall;
            memcpy(w, tr->wall_node, p.n_wall);
            fx->wall_node = w;
            fx->wall_fsub = w + (tr->wall_fsub - tr->wall_node);
            fx->wall_vsub = w + (tr->wall_vsub - tr->wall_node);
        }
        fx->table = block(tr->sky_wt, p.n_table, (int32_t *)(void *)(base + p.o_table));
        for (k = 0; k < 3 * tr->nc; k++) {
            tf[k] = tr->sky_w[k];
        }
        fx->sky_w = block(tf, 3u * (size_t)tr->nc, (int32_t *)(void *)(base + p.o_skyw));
        fx->sun_up = tr->sun_up;
        v3q(tr->sun_w, fx->sun_w);
        fx->sun_e[0] = rad(tr->sun_e.x, fx->rs);
        fx->sun_e[1] = rad(tr->sun_e.y, fx->rs);
        fx->sun_e[2] = rad(tr->sun_e.z, fx->rs);
        fx->sun_disc = tr->sun_s2 > 0.0f;
        for (k = 0; k < 16; k++) {
            v3q(tr->sun_pat_a[k], fx->pat_a[k]);
            v3q(tr->sun_pat_w[k], fx->pat_w[k]);
        }
        if (tr->sun_map != NULL && tr->sun_map_ready) {
            uint16_t *m = (uint16_t *)(void *)(base + p.o_smap);
            memcpy(m, tr->sun_map, (size_t)GR_TR_SUN_MAP * GR_TR_SUN_MAP * 2u);
            fx->sun_map = m;
            fx->sm_x0 = q16(tr->sm_x0);
            fx->sm_z0 = q16(tr->sm_z0);
            fx->sm_dx = q16(tr->sm_dx);
            fx->sm_dz = q16(tr->sm_dz);
            fx->sm_unit = (int64_t)(((double)tr->sm_unit * 4294967296.0) + 0.5);
            fx->sm_inv_dx = q16(1.0f / tr->sm_dx);
            fx->sm_inv_dz = q16(1.0f / tr->sm_dz);
        }
        if (tr->sun_v != NULL) {
            int32_t *g = (int32_t *)(void *)(base + p.o_sgrid);
            for (i = 0; i < (size_t)tr->vnx * tr->vnz * tr->vny; i++) {
                g[i] = q16(tr->sun_v[i]);
            }
            fx->sun_grid = g;
        }
    }

    /* the tone map */
    tone_table(fx->rs, 1.0f, tone, fx->tone0);
    {
        uint64_t t[255];
        tone_table(fx->rs, gr_exposure_scale(exposure_stops), tone, t);
        for (k = 0; k < 255; k++) {
            fx->tone_at[k] = (t[k] > 0xffffffffu) ? 0xffffffffu : (uint32_t)t[k];
        }
    }
    return GR_OK;
}
