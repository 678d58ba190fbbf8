/*
 * frame.c - a frame in integers: the shader's and the transport's fast
 * path (src/shade/shader.c, src/transport/transport.c) step for step, in
 * the formats of grotto/fixed.h. Each function names the float one it
 * follows; where the arithmetic differs (a table instead of a formula, a
 * block exponent), the comment says so. docs/fixed.md has the error of
 * each part against the float build.
 *
 * Primary visibility is by camera rays through the integer BVH (the float
 * build's --primary raycast): the cave and the mean surface.
 */
#include "fx_int.h"

#include <string.h>

typedef struct fx_parts {
    uint32_t refl[3], floor_sun[3], floor_sky[3], scat_sun[3], scat_sky[3], rock_below[3];
    uint32_t rock[3], other[3];
    int water;
} fx_parts;

static void v_madd(const int32_t *a, const int32_t *d, int32_t t, int32_t *out)
{
    int k = 0;
    for (k = 0; k < 3; k++) {
        out[k] = a[k] + fx_mul(d[k], t);
    }
}

static void zero3(uint32_t *v)
{
    v[0] = v[1] = v[2] = 0;
}

/* ---- the sky seen along a direction ---- */

/* The octahedral coordinate of unit d, each in [-1, 1] (Q16.16). */
static void octa(const int32_t *d, int32_t *px, int32_t *pz)
{
    int64_t s = (int64_t)(d[0] < 0 ? -d[0] : d[0]) + (d[1] < 0 ? -d[1] : d[1]) +
                (d[2] < 0 ? -d[2] : d[2]);
    int32_t x = gr__fx_div(d[0], s), z = gr__fx_div(d[2], s);
    if (d[1] < 0) {
        int32_t ax = (x < 0) ? -x : x, az = (z < 0) ? -z : z;
        int32_t nx = FX_ONE - az, nz = FX_ONE - ax;
        x = (x < 0) ? -nx : nx;
        z = (z < 0) ? -nz : nz;
    }
    *px = x;
    *pz = z;
}

/* Table coordinate of p in [-1, 1] over n texels: cell and fraction. */
static void texel(int32_t p, int n, int *i, uint32_t *f)
{
    int64_t t = fx_sar(((int64_t)p + FX_ONE) * n, 1) - (FX_ONE / 2);
    int64_t top = (int64_t)(n - 1) * FX_ONE;
    t = (t < 0) ? 0 : ((t > top) ? top : t);
    *i = (int)(t >> 16);
    if (*i > n - 2) {
        *i = n - 2;
    }
    *f = (uint32_t)(t - ((int64_t)*i * FX_ONE));
}

/* gr_sky_radiance + gr_sun_radiance along unit d. */
static void sky_at(const gr_fx *fx, const int32_t *d, uint32_t *out)
{
    int32_t px = 0, pz = 0;
    int ix = 0, iz = 0, c = 0, n = fx->sky_n;
    uint32_t fu = 0, fv = 0;
    const uint32_t *a, *b, *e, *g;
    octa(d, &px, &pz);
    texel(px, n, &ix, &fu);
    texel(pz, n, &iz, &fv);
    a = &fx->sky[3 * ((iz * n) + ix)];
    b = a + 3;
    e = a + (3 * n);
    g = e + 3;
    for (c = 0; c < 3; c++) {
        uint64_t lo = ((uint64_t)a[c] * (FX_ONE - fu)) + ((uint64_t)b[c] * fu);
        uint64_t hi = ((uint64_t)e[c] * (FX_ONE - fu)) + ((uint64_t)g[c] * fu);
        uint64_t v = ((lo >> 8) * (FX_ONE - fv)) + ((hi >> 8) * fv);
        out[c] = fx_sat32((v + ((uint64_t)1 << 23)) >> 24);
    }
    if (fx->sun_cos_r < FX_ONE30) {
        /* the disc's edge is 1e-5 from its cosine: the dot in Q32 */
        int64_t dd = ((int64_t)d[0] * fx->sun_dir[0]) + ((int64_t)d[1] * fx->sun_dir[1]) +
                     ((int64_t)d[2] * fx->sun_dir[2]);
        if (dd >= (int64_t)fx->sun_cos_r * 4) {
            for (c = 0; c < 3; c++) {
                out[c] = fx_addsat(out[c], fx->sun_rad[c]);
            }
        }
    }
}

/* ---- the sun under the water (transport/path.c) ---- */

static int occluded(const gr_fx *fx, const int32_t *o, const int32_t *d, int32_t tmax)
{
    fx_ray r;
    if (fx->bvh.n_nodes == 0) {
        return 0;
    }
    gr__fx_ray(&r, o, d, tmax);
    return gr__fx_occluded(&fx->bvh, &r);
}

/* path_clear: the water segment from p up along w, then the air above. */
static int path_clear(const gr_fx *fx, const int32_t *p, const int32_t *w, const int32_t *air)
{
    int32_t l = (p[1] < 0) ? gr__fx_div(-(int64_t)p[1], w[1]) : 0, top[3];
    v_madd(p, w, l, top);
    top[1] = FX_EPS;
    if (fx->underwater && l > 0 && occluded(fx, p, w, l)) {
        return 0;
    }
    return !occluded(fx, top, air, FX_FAR);
}

/* gr_transport_sun_dir_visible */
static int dir_visible(const gr_fx *fx, const int32_t *p, int j)
{
    if (!fx->sun_up) {
        return 0;
    }
    if (!fx->sun_disc) {
        return path_clear(fx, p, fx->sun_w, fx->sun_dir);
    }
    j %= 16;
    if (fx->pat_a[j][1] <= 0) {
        return 0;
    }
    return path_clear(fx, p, fx->pat_w[j], fx->pat_a[j]);
}

/* gr_transport_sun_visible, Q16.16: the outer ring first. */
static int32_t sun_visible(const gr_fx *fx, const int32_t *p)
{
    int j = 0, n = 0;
    if (!fx->sun_up) {
        return 0;
    }
    if (!fx->sun_disc) {
        return dir_visible(fx, p, 0) ? FX_ONE : 0;
    }
    for (j = 0; j < 4; j++) {
        n += dir_visible(fx, p, j);
    }
    if (n == 0 || n == 4) {
        return (n == 4) ? FX_ONE : 0;
    }
    for (j = 4; j < 16; j++) {
        n += dir_visible(fx, p, j);
    }
    return n * (FX_ONE / 16);
}

/* Grid coordinate (transport.c's cell): v - a times nodes per metre s. */
static void cell(int32_t v, int32_t a, int32_t s, int n, int *i, int32_t *f)
{
    int64_t t = fx_sar(((int64_t)v - a) * s, 16), top = (int64_t)(n - 1) * FX_ONE;
    if (t <= 0) {
        t = 0;
    }
    if (t >= top) {
        *i = n - 2;
        *f = FX_ONE;
        return;
    }
    *i = (int)(t >> 16);
    *f = (int32_t)(t - ((int64_t)*i * FX_ONE));
}

/* The first rock's distance from (x, 0, z) down the refracted sun
 * (FX_FAR: none): the water segment of path_clear. */
static int32_t down_to_rock(const gr_fx *fx, int32_t x, int32_t z)
{
    int32_t o[3], d[3];
    fx_ray r;
    fx_hit h;
    if (!fx->underwater || fx->bvh.n_nodes == 0) {
        return FX_FAR;
    }
    o[0] = x;
    o[1] = 0;
    o[2] = z;
    d[0] = -fx->sun_w[0];
    d[1] = -fx->sun_w[1];
    d[2] = -fx->sun_w[2];
    gr__fx_ray(&r, o, d, FX_FAR);
    return gr__fx_closest(&fx->bvh, &r, &h) ? h.t : FX_FAR;
}

/* The start of code k's band, Q16.16. */
static int64_t sm_low(const gr_fx *fx, uint32_t k)
{
    return fx_sar((int64_t)(k - 1u) * fx->sm_unit, 16);
}

/* sun_map_at: 1 visible, 0 not, -1 outside the map. */
static int sun_map_at(const gr_fx *fx, const int32_t *p)
{
    int32_t l = gr__fx_div(-(int64_t)p[1], fx->sun_w[1]);
    int64_t x = (int64_t)p[0] + fx_mul(fx->sun_w[0], l), z = (int64_t)p[2] + fx_mul(fx->sun_w[2], l);
    int64_t u = fx_sar((x - fx->sm_x0) * fx->sm_inv_dx, 16), v = fx_sar((z - fx->sm_z0) * fx->sm_inv_dz, 16);
    uint32_t k = 0, iu = 0, iv = 0;
    if (u < 0 || v < 0 || u >= ((int64_t)GR_TR_SUN_MAP << 16) || v >= ((int64_t)GR_TR_SUN_MAP << 16)) {
        return -1;
    }
    iu = (uint32_t)(u >> 16);
    iv = (uint32_t)(v >> 16);
    k = fx->sun_map[((size_t)iv * GR_TR_SUN_MAP) + iu];
    if (k == 0u) {
        return 0;
    }
    if (l < sm_low(fx, k)) {
        return 1;
    }
    if (k < 0xffffu && l >= sm_low(fx, k + 1u)) {
        return 0;
    }
    /* within the band: the texel's own distance, traced */
    return l < down_to_rock(fx, fx->sm_x0 + (int32_t)(((int64_t)fx->sm_dx * (2 * iu + 1)) / 2),
                            fx->sm_z0 + (int32_t)(((int64_t)fx->sm_dz * (2 * iv + 1)) / 2));
}

/* transport.c's sun_vis, Q16.16. */
static int32_t sun_vis(const gr_fx *fx, const int32_t *p, int j)
{
    int ix = 0, iz = 0, iy = 0;
    int32_t fxx = 0, fz = 0, fy = 0, a = 0, b = 0, c = 0, d = 0;
    size_t plane = (size_t)fx->vnx * (size_t)fx->vnz, o = 0, nx = (size_t)fx->vnx;
    const int32_t *v = fx->sun_grid;
    if (v == NULL) {
        if (j >= 0 && fx->sun_map != NULL && fx->sun_up) {
            int m = sun_map_at(fx, p);
            if (m >= 0) {
                return m ? FX_ONE : 0;
            }
        }
        if (j < 0) {
            return sun_visible(fx, p);
        }
        return dir_visible(fx, p, j) ? FX_ONE : 0;
    }
    if (!fx->sun_up) {
        return 0;
    }
    cell(p[0], fx->x0, fx->vsx, fx->vnx, &ix, &fxx);
    cell(p[2], fx->z0, fx->vsz, fx->vnz, &iz, &fz);
    cell(-p[1], 0, fx->vsy, fx->vny, &iy, &fy);
    o = ((size_t)iy * plane) + (size_t)((iz * fx->vnx) + ix);
    a = v[o] + fx_mul(fxx, v[o + 1] - v[o]);
    b = v[o + nx] + fx_mul(fxx, v[o + nx + 1] - v[o + nx]);
    c = v[o + plane] + fx_mul(fxx, v[o + plane + 1] - v[o + plane]);
    d = v[o + plane + nx] + fx_mul(fxx, v[o + plane + nx + 1] - v[o + plane + nx]);
    a = a + fx_mul(fz, b - a);
    c = c + fx_mul(fz, d - c);
    return a + fx_mul(fy, c - a);
}

/* gr__tr_sun_at: sun_e k e^{-sigma_t l}, radiance units (k Q16.16). */
static void sun_at(const gr_fx *fx, int32_t l, int32_t k, uint32_t *out)
{
    int c = 0;
    for (c = 0; c < 3; c++) {
        uint32_t a = gr__fx_exp_neg(fx_mul(fx->sigma_t[c], l));
        uint64_t v = ((uint64_t)fx->sun_e[c] * (uint32_t)(k < 0 ? 0 : k)) >> 16;
        out[c] = fx_mul30u(fx_sat32(v), a);
    }
}

/* gr_transport_sun_irradiance under the water, at p with normal n. */
static void sun_irradiance(const gr_fx *fx, const int32_t *p, const int32_t *n, uint32_t *out)
{
    int32_t c = fx_dot(n, fx->sun_w), vis = 0, l = 0;
    zero3(out);
    if (!fx->sun_up || c <= 0) {
        return;
    }
    vis = sun_visible(fx, p);
    if (vis <= 0) {
        return;
    }
    l = (p[1] < 0) ? gr__fx_div(-(int64_t)p[1], fx->sun_w[1]) : 0;
    sun_at(fx, l, fx_mul(c, vis), out);
}

/* ---- the rock (shader.c's rock_radiance) ---- */

static void rock_radiance(const gr_fx *fx, const int32_t *p, uint32_t prim, int32_t u, int32_t v,
                          const int32_t *d, uint32_t *out)
{
    const uint32_t *ix = &fx->idx[3 * (size_t)prim];
    uint32_t i0 = ix[0], i1 = ix[1], i2 = ix[2], side = 0;
    int32_t w0 = FX_ONE - u - v, n[3], gn[3], pe[3];
    int64_t g[3], e1[3], e2[3];
    uint64_t e[3];
    int k = 0;
    zero3(out);
    if (p[1] < 0 && !fx->has_tr) {
        return;
    }
    if (w0 < 0) {
        w0 = 0;
    }
    for (k = 0; k < 3; k++) {
        n[k] = fx_mul(fx->vnormal[(3 * i0) + k], w0) + fx_mul(fx->vnormal[(3 * i1) + k], u) +
               fx_mul(fx->vnormal[(3 * i2) + k], v);
        e1[k] = (int64_t)fx->vpos[(3 * i1) + k] - fx->vpos[(3 * i0) + k];
        e2[k] = (int64_t)fx->vpos[(3 * i2) + k] - fx->vpos[(3 * i0) + k];
    }
    /* the geometric normal decides the side; reduced to below 2^30 */
    g[0] = (e1[1] * e2[2]) - (e1[2] * e2[1]);
    g[1] = (e1[2] * e2[0]) - (e1[0] * e2[2]);
    g[2] = (e1[0] * e2[1]) - (e1[1] * e2[0]);
    while (g[0] >= ((int64_t)1 << 30) || g[0] <= -((int64_t)1 << 30) || g[1] >= ((int64_t)1 << 30) ||
           g[1] <= -((int64_t)1 << 30) || g[2] >= ((int64_t)1 << 30) || g[2] <= -((int64_t)1 << 30)) {
        for (k = 0; k < 3; k++) {
            g[k] = fx_sar(g[k], 1);
        }
    }
    for (k = 0; k < 3; k++) {
        gn[k] = (int32_t)g[k];
    }
    if (((int64_t)gn[0] * d[0]) + ((int64_t)gn[1] * d[1]) + ((int64_t)gn[2] * d[2]) > 0) {
        side = 1;
        for (k = 0; k < 3; k++) {
            gn[k] = -gn[k];
            n[k] = -n[k];
        }
    }
    gr__fx_normalize(n);
    if (((int64_t)n[0] * gn[0]) + ((int64_t)n[1] * gn[1]) + ((int64_t)n[2] * gn[2]) <= 0) {
        for (k = 0; k < 3; k++) {
            n[k] = gn[k];
        }
        gr__fx_normalize(n);
    }
    for (k = 0; k < 3; k++) {
        e[k] = 0;
        if (p[1] >= 0) {
            /* the stand-in ambient: view factor (1 - n.y) / 2 */
            e[k] = ((uint64_t)fx->ambient[k] * (uint32_t)(FX_ONE - n[1])) >> 17;
        }
    }
    for (k = 0; k < 3; k++) {
        const uint32_t *sv = &fx->skyvis[3 * side];
        uint64_t add = (((uint64_t)sv[(6 * i0) + k] * (uint32_t)w0) + ((uint64_t)sv[(6 * i1) + k] * (uint32_t)u) +
                        ((uint64_t)sv[(6 * i2) + k] * (uint32_t)v)) >> 16;
        if (fx->waterlight != NULL && p[1] >= 0) {
            const uint32_t *wl = &fx->waterlight[3 * side];
            add += (((uint64_t)wl[(6 * i0) + k] * (uint32_t)w0) + ((uint64_t)wl[(6 * i1) + k] * (uint32_t)u) +
                    ((uint64_t)wl[(6 * i2) + k] * (uint32_t)v)) >> 16;
        }
        e[k] += add;
    }
    v_madd(p, n, FX_EPS, pe);
    if (p[1] < 0) {
        uint32_t s[3];
        sun_irradiance(fx, pe, n, s);
        for (k = 0; k < 3; k++) {
            e[k] += s[k];
        }
    } else {
        int32_t cs = fx_dot(n, fx->sun_dir);
        if (cs > 0 && !occluded(fx, pe, fx->sun_dir, FX_FAR)) {
            for (k = 0; k < 3; k++) {
                e[k] += ((uint64_t)fx->sun_irr[k] * (uint32_t)cs) >> 16;
            }
        }
    }
    for (k = 0; k < 3; k++) {
        out[k] = fx_sat32((fx_sat32(e[k]) * (uint64_t)(uint32_t)fx->albedo_pi[k]) >> 16);
    }
}

/* trace_above: the rock or the sky and the sun along the ray. */
static int trace_above(const gr_fx *fx, const int32_t *o, const int32_t *d, uint32_t *out)
{
    fx_ray r;
    fx_hit h;
    if (fx->bvh.n_nodes > 0) {
        gr__fx_ray(&r, o, d, FX_FAR);
        if (gr__fx_closest(&fx->bvh, &r, &h)) {
            int32_t p[3];
            v_madd(o, d, h.t, p);
            rock_radiance(fx, p, h.prim, h.u, h.v, d, out);
            return 1;
        }
    }
    sky_at(fx, d, out);
    return 0;
}

/* ---- the transmitted light (transport.c's gr_transport_pixel) ---- */

/* seg_rec: the exact integral of e^{-k l} over equal steps, by recurrence:
 * q in Q2.30, r = e^{-k dl} in Q2.30, w = (1 - r) / k in Q16.16 metres. */
typedef struct fx_seg {
    uint32_t q, r;
    int32_t w;
} fx_seg;

static void seg_init(fx_seg *s, int32_t k, int32_t dl)
{
    int32_t kdl = fx_mul(k, dl);
    s->q = FX_ONE30;
    s->r = gr__fx_exp_neg(kdl);
    if (kdl < 7 || k < 64) {
        /* k dl < 1e-4 or k < 1e-3 / m: the midpoint form */
        s->w = (int32_t)(((int64_t)dl * gr__fx_exp_neg(kdl / 2)) >> 30);
    } else {
        s->w = (int32_t)(((int64_t)(FX_ONE30 - s->r) * 4) / k);
    }
}

static int32_t seg_next(fx_seg *s)
{
    int32_t v = (int32_t)(((int64_t)s->q * s->w) >> 30);
    s->q = (uint32_t)(((uint64_t)s->q * s->r) >> 30);
    return v;
}

/* The volume's nodes touched by the march, each with its weight per
 * channel (metres, Q32), dotted with its coefficients once at the end:
 * the same as interpolating at every step, by linearity, and exact in
 * integers whatever the order. */
#define NODE_SLOTS 128
typedef struct fx_nodes {
    uint32_t key[NODE_SLOTS];
    int64_t w[NODE_SLOTS][3];
    int used;
} fx_nodes;

static void node_flush(const gr_fx *fx, fx_nodes *na, int64_t *acc)
{
    int s = 0, c = 0, k = 0, nc = fx->nc;
    for (s = 0; s < NODE_SLOTS && na->used > 0; s++) {
        const int32_t *e = NULL;
        if (na->key[s] == 0u) {
            continue;
        }
        e = &fx->vol_e.m[(size_t)(na->key[s] - 1u) * 3u * (size_t)nc];
        for (c = 0; c < 3; c++) {
            int64_t w = fx_rsh(na->w[s][c], 12); /* Q20: below 2^30 for rays under 1 km */
            for (k = 0; k < nc; k++) {
                acc[(c * nc) + k] += w * e[(c * nc) + k];
            }
        }
        na->key[s] = 0u;
        na->used--;
    }
    na->used = 0;
}

static void node_add(const gr_fx *fx, fx_nodes *na, uint32_t node, const int32_t *seg, int32_t f,
                     int64_t *acc)
{
    uint32_t h = (node * 2654435761u) & (uint32_t)(NODE_SLOTS - 1);
    if (na->used >= NODE_SLOTS / 2) {
        node_flush(fx, na, acc);
    }
    while (na->key[h] != 0u && na->key[h] != node + 1u) {
        h = (h + 1u) & (uint32_t)(NODE_SLOTS - 1);
    }
    if (na->key[h] == 0u) {
        na->key[h] = node + 1u;
        na->w[h][0] = na->w[h][1] = na->w[h][2] = 0;
        na->used++;
    }
    na->w[h][0] += (int64_t)f * seg[0];
    na->w[h][1] += (int64_t)f * seg[1];
    na->w[h][2] += (int64_t)f * seg[2];
}

/* The linear weights w (Q16.16) of the nq corners idx (point indices)
 * renormalised over those the sub-cell's mask keeps, else over those in
 * the water, else unchanged (transport/walls.c). */
static void wall_weights(const gr_fx *fx, const uint32_t *idx, int32_t *w, int nq, uint8_t mask)
{
    int64_t s = 0;
    int q = 0, pass = 0;
    for (pass = 0; pass < 2; pass++) {
        s = 0;
        for (q = 0; q < nq; q++) {
            if ((pass == 0) ? ((mask >> q) & 1u) : fx->wall_node[idx[q]]) {
                s += w[q];
            }
        }
        if (s > 0) {
            break;
        }
    }
    if (s <= 0) {
        return;
    }
    for (q = 0; q < nq; q++) {
        int ok = (pass == 0) ? (int)((mask >> q) & 1u) : (int)fx->wall_node[idx[q]];
        w[q] = ok ? gr__fx_div(w[q], s) : 0;
    }
}

/* Point i's position for the walls' segments (walls.c's test_pos), Q16.16:
 * inside the water by FX_EPS. */
static void wall_pos(const gr_fx *fx, uint32_t i, int32_t *p)
{
    uint32_t nf = (uint32_t)(fx->fnx * fx->fnz);
    int cx = 0, cz = 0, lev = 0, nx = fx->fnx, nz = fx->fnz, ny = 2;
    int64_t y = -(int64_t)fx->depth;
    if (i < nf) {
        cx = (int)(i % (uint32_t)fx->fnx);
        cz = (int)(i / (uint32_t)fx->fnx);
    } else {
        uint32_t v = i - nf, plane = (uint32_t)(fx->vnx * fx->vnz), r = v % plane;
        nx = fx->vnx;
        nz = fx->vnz;
        ny = fx->vny;
        cx = (int)(r % (uint32_t)fx->vnx);
        cz = (int)(r / (uint32_t)fx->vnx);
        lev = (int)(v / plane);
        y = -(int64_t)gr__fx_div((int64_t)fx->depth * lev, (int64_t)(ny - 1) * FX_ONE);
    }
    p[0] = fx->x0 + gr__fx_div((int64_t)(fx->x1 - fx->x0) * cx, (int64_t)(nx - 1) * FX_ONE);
    p[2] = fx->z0 + gr__fx_div((int64_t)(fx->z1 - fx->z0) * cz, (int64_t)(nz - 1) * FX_ONE);
    y = (y < -(int64_t)fx->depth + FX_EPS) ? -(int64_t)fx->depth + FX_EPS : y;
    p[1] = (int32_t)((y > -FX_EPS) ? -FX_EPS : y);
}

/* walls.c's trace: the corners in the water that p sees along clear
 * segments. */
static uint8_t wall_trace(const gr_fx *fx, const int32_t *pin, const uint32_t *idx, int nq)
{
    int32_t p[3] = {pin[0], pin[1], pin[2]}, c[3], d[3];
    uint8_t mask = 0u;
    int q = 0, k = 0;
    p[1] = (p[1] < -fx->depth + FX_EPS) ? -fx->depth + FX_EPS : p[1];
    p[1] = (p[1] > -FX_EPS) ? -FX_EPS : p[1];
    for (q = 0; q < nq; q++) {
        uint64_t l2 = 0;
        int32_t len = 0;
        if (!fx->wall_node[idx[q]]) {
            continue;
        }
        wall_pos(fx, idx[q], c);
        for (k = 0; k < 3; k++) {
            d[k] = c[k] - p[k];
            l2 += (uint64_t)((int64_t)d[k] * d[k]);
        }
        len = (int32_t)gr__fx_isqrt64(l2);
        if (len <= 0) {
            mask = (uint8_t)(mask | (1u << q));
            continue;
        }
        for (k = 0; k < 3; k++) {
            d[k] = gr__fx_div(d[k], len);
        }
        if (!occluded(fx, p, d, len)) {
            mask = (uint8_t)(mask | (1u << q));
        }
    }
    return mask;
}

/* Sub-cell index (of 4 a side; 2 with half) of a fraction in Q16.16. */
static int sub4(int32_t f) { return (f >= FX_ONE) ? 3 : (int)(f >> 14); }
static int sub2(int32_t f) { return (f >= FX_ONE) ? 1 : (int)(f >> 15); }

/* The share of the open water's fields at (x, z) (transport.c's
 * open_share), Q16.16. */
static int32_t open_share(const gr_fx *fx, int32_t x, int32_t z)
{
    int64_t d = (int64_t)fx->x0 - x, t = 0;
    d = ((int64_t)x - fx->x1 > d) ? (int64_t)x - fx->x1 : d;
    d = ((int64_t)fx->z0 - z > d) ? (int64_t)fx->z0 - z : d;
    d = ((int64_t)z - fx->z1 > d) ? (int64_t)z - fx->z1 : d;
    if (!fx->open_ready || d <= 0) {
        return 0;
    }
    t = fx_sar(d * fx->open_inv, 16);
    return (t >= FX_ONE) ? FX_ONE : (int32_t)t;
}

static void vol_add(const gr_fx *fx, const int32_t *p, const int32_t *seg, fx_nodes *na, int64_t *acc)
{
    int ix = 0, iz = 0, iy = 0, q = 0;
    int32_t fxx = 0, fz = 0, fy = 0, t = open_share(fx, p[0], p[2]), keep = FX_ONE - t;
    uint32_t plane = (uint32_t)(fx->vnx * fx->vnz);
    cell(p[0], fx->x0, fx->vsx, fx->vnx, &ix, &fxx);
    cell(p[2], fx->z0, fx->vsz, fx->vnz, &iz, &fz);
    cell(-p[1], 0, fx->vsy, fx->vny, &iy, &fy);
    if (t > 0) {
        /* past the extent: toward the open water's column, by depth */
        uint32_t nv = plane * (uint32_t)fx->vny;
        node_add(fx, na, nv + (uint32_t)iy, seg, fx_mul(t, FX_ONE - fy), acc);
        node_add(fx, na, nv + (uint32_t)iy + 1u, seg, fx_mul(t, fy), acc);
        if (keep <= 0) {
            return;
        }
    }
    if (fx->wall_vsub != NULL) {
        uint32_t n0 = ((uint32_t)iy * plane) + (uint32_t)((iz * fx->vnx) + ix);
        uint8_t mask = fx->wall_vsub[((size_t)n0 * GR_TR_WALL_VSUB) +
                                     (size_t)((sub2(fy) * 16) + (sub4(fz) * 4) + sub4(fxx))];
        if (mask != 0xffu) {
            uint32_t idx[8], nf = (uint32_t)(fx->fnx * fx->fnz);
            int32_t w[8];
            for (q = 0; q < 8; q++) {
                int dx = q & 1, dz = (q >> 1) & 1, dy = q >> 2;
                w[q] = fx_mul(fx_mul(dx ? fxx : FX_ONE - fxx, dz ? fz : FX_ONE - fz), dy ? fy : FX_ONE - fy);
                idx[q] = nf + n0 + ((uint32_t)dy * plane) + (uint32_t)((dz * fx->vnx) + dx);
            }
            if (mask == 0u) {
                mask = wall_trace(fx, p, idx, 8);
            }
            wall_weights(fx, idx, w, 8, mask);
            for (q = 0; q < 8; q++) {
                w[q] = (t > 0) ? fx_mul(w[q], keep) : w[q];
                if (w[q] > 0) {
                    node_add(fx, na, idx[q] - nf, seg, w[q], acc);
                }
            }
            return;
        }
    }
    for (q = 0; q < 8; q++) {
        int dx = q & 1, dz = (q >> 1) & 1, dy = q >> 2;
        int32_t w = fx_mul(fx_mul(dx ? fxx : FX_ONE - fxx, dz ? fz : FX_ONE - fz), dy ? fy : FX_ONE - fy);
        uint32_t n = ((uint32_t)(iy + dy) * plane) + (uint32_t)(((iz + dz) * fx->vnx) + ix + dx);
        w = (t > 0) ? fx_mul(w, keep) : w;
        if (w > 0) {
            node_add(fx, na, n, seg, w, acc);
        }
    }
}

/* Bilinear reads of a block array at cell (ix, iz) of a row of nx nodes,
 * m values a node: mantissas, the block's exponent unchanged. */
static void bilerp(const int32_t *base, int nx, int ix, int iz, int32_t fxx, int32_t fz, int m,
                   int32_t *out)
{
    const int32_t *a = &base[(size_t)((iz * nx) + ix) * (size_t)m], *b = a + m;
    const int32_t *c = a + ((size_t)nx * (size_t)m), *d = c + m;
    int k = 0;
    for (k = 0; k < m; k++) {
        int32_t lo = a[k] + fx_mul(fxx, b[k] - a[k]);
        int32_t hi = c[k] + fx_mul(fxx, d[k] - c[k]);
        out[k] = lo + fx_mul(fz, hi - lo);
    }
}

/* The table's W at the view wv (table_at). */
static void table_at(const gr_fx *fx, const int32_t *wv, int32_t *out)
{
    const int n1 = GR_TR_TABLE - 1;
    int64_t tx = fx_sar((fx_mul(wv[0], fx->ior) + (int64_t)FX_ONE) * n1, 1);
    int64_t tz = fx_sar((fx_mul(wv[2], fx->ior) + (int64_t)FX_ONE) * n1, 1);
    int64_t top = (int64_t)n1 * FX_ONE;
    int ix = 0, iz = 0;
    tx = (tx < 0) ? 0 : ((tx > top) ? top : tx);
    tz = (tz < 0) ? 0 : ((tz > top) ? top : tz);
    ix = (int)(tx >> 16);
    iz = (int)(tz >> 16);
    ix = (ix > n1 - 1) ? n1 - 1 : ix;
    iz = (iz > n1 - 1) ? n1 - 1 : iz;
    bilerp(fx->table.m, GR_TR_TABLE, ix, iz, (int32_t)(tx - ((int64_t)ix * FX_ONE)),
           (int32_t)(tz - ((int64_t)iz * FX_ONE)), 3 * fx->nc, out);
}

/* Table tab at t (Q16.16 in units of its step, 0 .. n), linear. */
static uint32_t table_lerp(const uint32_t *tab, int n, int64_t t)
{
    int i = (int)(t >> 16);
    uint32_t f = (uint32_t)(t & 0xffff);
    if (i >= n) {
        return tab[n];
    }
    return (uint32_t)(((uint64_t)tab[i] * (FX_ONE - f) + (uint64_t)tab[i + 1] * f) >> 16);
}

/* F(c) for c in [0, 1] (Q16.16) from the table of 1025, Q2.30. */
static uint32_t fresnel(const gr_fx *fx, int32_t c)
{
    return table_lerp(fx->fresnel, 1024, (int64_t)(c < 0 ? 0 : (c > FX_ONE ? FX_ONE : c)) * 1024);
}

/* HG at cos c (Q16.16) from the table of 2049, Q16.16. */
static uint32_t phase(const gr_fx *fx, int32_t c)
{
    return table_lerp(fx->phase, 2048,
                      ((int64_t)(c < -FX_ONE ? -FX_ONE : (c > FX_ONE ? FX_ONE : c)) + FX_ONE) * 1024);
}

/* Sum of a . b over n mantissas, rescaled: *e receives the exponent. */
static fx_xf dot_block(const int64_t *a, int ae, const int32_t *b, int be, int n)
{
    int64_t mx = 0, s = 0;
    int k = 0, sh = 0;
    for (k = 0; k < n; k++) {
        int64_t v = (a[k] < 0) ? -a[k] : a[k];
        mx = (v > mx) ? v : mx;
    }
    while ((mx >> sh) >= ((int64_t)1 << 30)) {
        sh++;
    }
    for (k = 0; k < n; k++) {
        s += fx_sar(a[k], sh) * b[k];
    }
    return fx_xf_of(s, ae + be + sh);
}

static void transport_pixel(const gr_fx *fx, const int32_t *x0, const int32_t *d, fx_parts *o)
{
    int32_t x[3], wv[3], len = 0, lend = 0, dl = 0, c30 = 0;
    uint32_t exit30 = 0, ph = 0;
    int64_t acc[3 * GR_TR_MAX_COEFFS], sun_acc[3] = {0, 0, 0}, h2 = 0;
    int32_t e[3 * GR_TR_MAX_COEFFS];
    fx_nodes na;
    fx_seg rv[3], rs[3];
    int nc = fx->nc, s = 0, k = 0, c = 0, hit = 0;
    fx_hit h;
    x[0] = x0[0];
    x[1] = 0;
    x[2] = x0[2];
    /* gr__tr_view */
    c30 = -d[1];
    if (c30 < 1) {
        return;
    }
    wv[0] = fx_mul(d[0], fx->inv_ior);
    wv[2] = fx_mul(d[2], fx->inv_ior);
    h2 = ((int64_t)wv[0] * wv[0]) + ((int64_t)wv[2] * wv[2]);
    if (h2 >= ((int64_t)1 << 32)) {
        return;
    }
    wv[1] = -(int32_t)gr__fx_isqrt64(((uint64_t)1 << 32) - (uint64_t)h2);
    if (wv[1] >= 0) {
        return;
    }
    exit30 = FX_ONE30 - fresnel(fx, c30);
    if (fx->physical) {
        exit30 = (uint32_t)(((uint64_t)exit30 * (uint32_t)fx_mul(fx->inv_ior, fx->inv_ior)) >> 16);
    }
    len = gr__fx_div(fx->depth, -wv[1]);
    hit = 0;
    if (fx->bvh.n_nodes > 0) {
        fx_ray r;
        gr__fx_ray(&r, x, wv, len);
        hit = gr__fx_closest(&fx->bvh, &r, &h);
    }
    lend = hit ? h.t : len;
    dl = lend / fx->steps;
    for (k = 0; k < 3 * nc; k++) {
        acc[k] = 0;
    }
    ph = phase(fx, fx_dot(fx->sun_w, wv));
    for (k = 0; k < NODE_SLOTS; k++) {
        na.key[k] = 0u;
    }
    na.used = 0;
    for (c = 0; c < 3; c++) {
        int32_t kvol = fx->sigma_t[c] + fx_mul(fx->vol_rate[c], -wv[1]);
        int32_t ksun = fx->sigma_t[c] + fx_mul(fx->sigma_t[c], gr__fx_div(-(int64_t)wv[1], fx->sun_w[1]));
        seg_init(&rv[c], kvol, dl);
        seg_init(&rs[c], fx->sun_up ? ksun : 0, dl);
    }
    for (s = 0; s < fx->steps; s++) {
        int32_t p[3], seg[3];
        v_madd(x, wv, (dl * s) + (dl / 2), p);
        for (c = 0; c < 3; c++) {
            seg[c] = seg_next(&rv[c]);
        }
        vol_add(fx, p, seg, &na, acc);
        if (fx->sun_up) {
            int32_t vis = sun_vis(fx, p, (s * 5) % 16);
            for (c = 0; c < 3; c++) {
                sun_acc[c] += (int64_t)vis * seg_next(&rs[c]);
            }
        }
    }
    node_flush(fx, &na, acc);
    table_at(fx, wv, e);
    for (c = 0; c < 3; c++) {
        fx_xf v = dot_block(&acc[c * nc], -(20 + fx->vol_e.sh), &e[c * nc], -fx->table.sh, nc);
        v = gr__fx_xf_mul(v, fx->sigma_s[c], -16);
        v = gr__fx_xf_mul(v, exit30, -30);
        o->scat_sky[c] = gr__fx_xf_rad(v, fx->rs);
        v = gr__fx_xf_mul(fx_xf_of(sun_acc[c], -32), fx->sigma_s[c], -16);
        v = gr__fx_xf_mul(v, ph, -16);
        v = gr__fx_xf_mul(v, exit30, -30);
        v = gr__fx_xf_mul(v, fx->sun_e[c], 0);
        o->scat_sun[c] = gr__fx_xf_rad(v, 0);
    }
    {
        uint32_t att[3];
        int32_t bottom[3];
        v_madd(x, wv, lend, bottom);
        for (c = 0; c < 3; c++) {
            att[c] = fx_mul30u(gr__fx_exp_neg(fx_mul(fx->sigma_t[c], lend)), exit30);
        }
        if (hit) {
            uint32_t rk[3];
            rock_radiance(fx, bottom, h.prim, h.u, h.v, wv, rk);
            for (c = 0; c < 3; c++) {
                o->rock_below[c] = fx_mul30u(rk[c], att[c]);
            }
            return;
        }
        {
            int ix = 0, iz = 0;
            int32_t fxx = 0, fz = 0;
            uint32_t esun[3] = {0, 0, 0};
            cell(bottom[0], fx->x0, fx->fsx, fx->fnx, &ix, &fxx);
            cell(bottom[2], fx->z0, fx->fsz, fx->fnz, &iz, &fz);
            bilerp(fx->floor_e.m, fx->fnx, ix, iz, fxx, fz, 3 * nc, e);
            if (fx->wall_fsub != NULL) {
                uint8_t mask = fx->wall_fsub[((size_t)((iz * fx->fnx) + ix) * GR_TR_WALL_FSUB) +
                                             (size_t)((sub4(fz) * 4) + sub4(fxx))];
                if (mask != 0x0fu) {
                    /* a cell a wall cuts: the corners the sub-cell sees */
                    uint32_t i0 = (uint32_t)((iz * fx->fnx) + ix);
                    uint32_t idx[4] = {i0, i0 + 1u, i0 + (uint32_t)fx->fnx, i0 + (uint32_t)fx->fnx + 1u};
                    int32_t w[4] = {fx_mul(FX_ONE - fxx, FX_ONE - fz), fx_mul(fxx, FX_ONE - fz),
                                    fx_mul(FX_ONE - fxx, fz), fx_mul(fxx, fz)};
                    const int32_t *fe = fx->floor_e.m;
                    size_t m = (size_t)(3 * nc);
                    if (mask == 0u) {
                        mask = wall_trace(fx, bottom, idx, 4);
                    }
                    wall_weights(fx, idx, w, 4, mask);
                    for (k = 0; k < 3 * nc; k++) {
                        e[k] = fx_mul(w[0], fe[(idx[0] * m) + (size_t)k]) + fx_mul(w[1], fe[(idx[1] * m) + (size_t)k]) +
                               fx_mul(w[2], fe[(idx[2] * m) + (size_t)k]) + fx_mul(w[3], fe[(idx[3] * m) + (size_t)k]);
                    }
                }
            }
            {
                int32_t t = open_share(fx, bottom[0], bottom[2]);
                const int32_t *ow = &fx->floor_e.m[(size_t)(fx->fnx * fx->fnz) * (size_t)(3 * nc)];
                for (k = 0; k < 3 * nc && t > 0; k++) {
                    e[k] += fx_mul(t, ow[k] - e[k]);
                }
            }
            if (fx->sun_up) {
                int32_t lp = gr__fx_div(fx->depth, fx->sun_w[1]);
                sun_at(fx, lp, fx_mul(sun_vis(fx, bottom, -1), fx->sun_w[1]), esun);
            }
            for (c = 0; c < 3; c++) {
                int64_t sum = 0;
                fx_xf v;
                for (k = 0; k < nc; k++) {
                    sum += (int64_t)e[(c * nc) + k] * fx->sky_w.m[(c * nc) + k];
                }
                v = gr__fx_xf_mul(fx_xf_of(sum, -(fx->floor_e.sh + fx->sky_w.sh)), fx->floor_fr[c], -16);
                v = gr__fx_xf_mul(v, att[c], -30);
                o->floor_sky[c] = gr__fx_xf_rad(v, fx->rs);
                o->floor_sun[c] = fx_mul30u((uint32_t)(((uint64_t)esun[c] * (uint32_t)fx->floor_fr[c]) >> 16),
                                            att[c]);
            }
        }
    }
}

/* ---- the water and the pixel (shader.c's water_radiance, radiance_parts) ---- */

/* The calm cave's factor at (x, z) and its gradient (calm_eval). */
static int32_t calm_at(const gr_fx *fx, int32_t x, int32_t z, int32_t *fgx, int32_t *fgz)
{
    int64_t ox = 0, oz = 0, d2 = 0;
    int32_t d = 0, u = 0, sm = 0, ds = 0, one_c = FX_ONE - fx->calm;
    *fgx = *fgz = 0;
    if (fx->calm >= FX_ONE) {
        return FX_ONE;
    }
    ox = (x < fx->bx0) ? (int64_t)x - fx->bx0 : ((x > fx->bx1) ? (int64_t)x - fx->bx1 : 0);
    oz = (z < fx->bz0) ? (int64_t)z - fx->bz0 : ((z > fx->bz1) ? (int64_t)z - fx->bz1 : 0);
    d2 = (ox * ox) + (oz * oz);
    if (d2 == 0) {
        return fx->calm;
    }
    if (fx->blend <= 0) {
        return FX_ONE;
    }
    d = (int32_t)gr__fx_isqrt64((uint64_t)d2);
    u = gr__fx_div(d, fx->blend);
    if (u >= FX_ONE || d == 0) {
        return FX_ONE;
    }
    sm = fx_mul(fx_mul(u, u), (3 * FX_ONE) - (2 * u));
    ds = gr__fx_div(fx_mul(6 * u, FX_ONE - u), fx->blend);
    *fgx = fx_mul(fx_mul(one_c, ds), gr__fx_div(ox, d));
    *fgz = fx_mul(fx_mul(one_c, ds), gr__fx_div(oz, d));
    return fx->calm + fx_mul(one_c, sm);
}

/* The wavy normal at rest position (x, z): gr_waves_sample's for the
 * Gerstner sum, in Q16.16 (a table sine of the phase in turns). */
static void wave_normal(const gr_fx *fx, int32_t x, int32_t z, int32_t *n)
{
    int64_t sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, zx = 0, zy = 0, zz = 0;
    int32_t f = 0, fgx = 0, fgz = 0, tx[3], tz[3];
    int i = 0;
    for (i = 0; i < fx->n_waves; i++) {
        const gr_fx_wave *g = &fx->waves[i];
        /* theta = k (d . x) + phase_t, in turns: the product wraps */
        int64_t dist = fx_sar(((int64_t)g->dx * x) + ((int64_t)g->dz * z), 16);
        uint32_t th = (uint32_t)(((uint64_t)dist * (uint64_t)g->kt) >> 16) + g->ph;
        int32_t sn = gr__fx_sin(th), cs = gr__fx_sin(th + 0x40000000u);
        int32_t qs = (int32_t)fx_rsh((int64_t)g->qa * sn, 30);
        int32_t qck = (int32_t)fx_rsh((int64_t)g->qak * cs, 30);
        int32_t ask = (int32_t)fx_rsh((int64_t)g->ak * sn, 30);
        sx -= fx_mul(g->dx, qs);
        sy += (int32_t)fx_rsh((int64_t)g->a * cs, 30);
        sz -= fx_mul(g->dz, qs);
        xx -= fx_mul(fx_mul(g->dx, g->dx), qck);
        xy -= fx_mul(g->dx, ask);
        xz -= fx_mul(fx_mul(g->dz, g->dx), qck);
        zx -= fx_mul(fx_mul(g->dx, g->dz), qck);
        zy -= fx_mul(g->dz, ask);
        zz -= fx_mul(fx_mul(g->dz, g->dz), qck);
    }
    f = calm_at(fx, x, z, &fgx, &fgz);
    /* dP/dx = e_x + f dD/dx + (df/dx) D, likewise in z; n = tz x tx */
    tx[0] = FX_ONE + fx_mul(f, (int32_t)xx) + fx_mul(fgx, (int32_t)sx);
    tx[1] = fx_mul(f, (int32_t)xy) + fx_mul(fgx, (int32_t)sy);
    tx[2] = fx_mul(f, (int32_t)xz) + fx_mul(fgx, (int32_t)sz);
    tz[0] = fx_mul(f, (int32_t)zx) + fx_mul(fgz, (int32_t)sx);
    tz[1] = fx_mul(f, (int32_t)zy) + fx_mul(fgz, (int32_t)sy);
    tz[2] = FX_ONE + fx_mul(f, (int32_t)zz) + fx_mul(fgz, (int32_t)sz);
    n[0] = fx_mul(tz[1], tx[2]) - fx_mul(tz[2], tx[1]);
    n[1] = fx_mul(tz[2], tx[0]) - fx_mul(tz[0], tx[2]);
    n[2] = fx_mul(tz[0], tx[1]) - fx_mul(tz[1], tx[0]);
    if (!gr__fx_normalize(n)) {
        n[0] = n[2] = 0;
        n[1] = FX_ONE;
    }
}

void gr_fx_set_time(gr_fx *fx, int32_t t)
{
    int i = 0;
    for (i = 0; fx != NULL && i < fx->n_waves; i++) {
        gr_fx_wave *g = &fx->waves[i];
        /* phase0 - omega t, in turns (wrapping) */
        g->ph = g->ph0 - (uint32_t)(((uint64_t)(uint32_t)(t < 0 ? 0 : t) * (uint64_t)g->om) >> 16);
    }
}

/* shader.c's water_radiance: R L_R of the mirror direction (about the
 * wavy normal, with its two rules for normals seen from behind and
 * mirror directions into the water), plus T L_T through the mean
 * surface. */
static void water_radiance(const gr_fx *fx, const int32_t *p, const int32_t *d, fx_parts *o)
{
    int32_t n[3] = {0, FX_ONE, 0}, c = 0, r[3], org[3];
    uint32_t lr[3], f = 0;
    int rock = 0, k = 0;
    o->water = 1;
    if (fx->has_tr) {
        transport_pixel(fx, p, d, o);
    }
    if (fx->n_waves > 0) {
        wave_normal(fx, p[0], p[2], n);
    }
    c = -fx_dot(d, n);
    for (k = 0; k < 3; k++) {
        r[k] = d[k] + fx_mul(2 * c, n[k]);
    }
    if (c <= 7) {
        c = 7; /* 1e-4 */
    }
    if (r[1] < 0) {
        r[1] = -r[1];
    }
    org[0] = p[0];
    org[1] = p[1] + FX_EPS;
    org[2] = p[2];
    rock = trace_above(fx, org, r, lr);
    if (rock && fx->black_reflection) {
        zero3(lr);
    }
    f = fresnel(fx, c);
    for (k = 0; k < 3; k++) {
        o->refl[k] = fx_mul30u(lr[k], f);
    }
}

static void cam_dir(const gr_fx *fx, int x, int y, int32_t *d)
{
    int k = 0;
    for (k = 0; k < 3; k++) {
        d[k] = fx->cam_fwd[k] + fx_mul(fx->cam_right[k], fx->sx[x]) + fx_mul(fx->cam_up[k], fx->sy[y]);
    }
    gr__fx_normalize(d);
}

/* The first rock along the camera ray: the rasterizer's triangle id
 * (0xffffffff: none) intersected exactly, or, where it has no answer (a
 * sample on an edge, the sky, the rasterizer off), the BVH. */
static int primary_hit(const gr_fx *fx, uint32_t id, const int32_t *org, const int32_t *d, fx_hit *h)
{
    fx_ray r;
    if (fx->bvh.n_nodes == 0) {
        return 0;
    }
    gr__fx_ray(&r, org, d, FX_FAR);
    if (fx->raster && id != 0xffffffffu) {
        const uint32_t *ix = &fx->idx[3 * (size_t)id];
        gr_fx_tri t;
        int k = 0;
        for (k = 0; k < 3; k++) {
            t.v0[k] = fx->vpos[(3 * ix[0]) + k];
            t.e1[k] = fx->vpos[(3 * ix[1]) + k] - t.v0[k];
            t.e2[k] = fx->vpos[(3 * ix[2]) + k] - t.v0[k];
        }
        t.prim = id;
        if (gr__fx_tri_hit(&t, &r, FX_FAR, h)) {
            return 1;
        }
    } else if (fx->raster && d[1] < 0) {
        return 0; /* the rasterizer saw no rock: the sea */
    }
    return gr__fx_closest(&fx->bvh, &r, h);
}

static void radiance_parts(const gr_fx *fx, int x, int y, uint32_t id, fx_parts *o)
{
    const int32_t *org = fx->cam_pos;
    int32_t d[3], tw = FX_FAR;
    fx_hit h;
    int rock = 0;
    memset(o, 0, sizeof *o);
    cam_dir(fx, x, y, d);
    if (d[1] < 0) {
        /* beyond 15 km the sea is the grids' edge and the open sky */
        tw = gr__fx_div(org[1], -d[1]);
        if (tw > 15000 * FX_ONE) {
            tw = 15000 * FX_ONE;
        }
    }
    rock = primary_hit(fx, id, org, d, &h);
    if (rock && h.t <= tw) {
        int32_t p[3];
        v_madd(org, d, h.t, p);
        rock_radiance(fx, p, h.prim, h.u, h.v, d, o->rock);
        return;
    }
    if (tw < FX_FAR) {
        int32_t p[3];
        v_madd(org, d, tw, p);
        p[1] = 0;
        water_radiance(fx, p, d, o);
        return;
    }
    sky_at(fx, d, o->other);
}

static void pick(const gr_fx *fx, const fx_parts *o, uint32_t *out)
{
    int c = 0;
    for (c = 0; c < 3; c++) {
        uint32_t tr = fx_addsat(fx_addsat(fx_addsat(o->floor_sun[c], o->floor_sky[c]),
                                          fx_addsat(o->scat_sun[c], o->scat_sky[c])),
                                o->rock_below[c]);
        uint32_t v = 0;
        switch (fx->aov) {
        case GR_AOV_REFLECTION: v = o->refl[c]; break;
        case GR_AOV_TRANSMISSION: v = tr; break;
        case GR_AOV_FLOOR_SUN: v = o->floor_sun[c]; break;
        case GR_AOV_FLOOR_SKY: v = o->floor_sky[c]; break;
        case GR_AOV_SCATTER_SUN: v = o->scat_sun[c]; break;
        case GR_AOV_SCATTER_SKY: v = o->scat_sky[c]; break;
        case GR_AOV_ROCK: v = o->rock[c]; break;
        case GR_AOV_WATER_MASK: v = o->water ? (1u << fx->rs) : 0u; break;
        case GR_AOV_TRANS_SUN: v = fx_addsat(o->floor_sun[c], o->scat_sun[c]); break;
        case GR_AOV_TRANS_SKY: v = fx_addsat(o->floor_sky[c], o->scat_sky[c]); break;
        default: v = fx_addsat(fx_addsat(fx_addsat(o->refl[c], tr), o->rock[c]), o->other[c]); break;
        }
        out[c] = v;
    }
}

size_t gr_fx_scratch_bytes(const gr_fx *fx)
{
    if (fx == NULL) {
        return 0;
    }
    return ((size_t)fx->sub_w * 8u) + ((size_t)fx->width * 24u);
}

void gr_fx_rows(const gr_fx *fx, int y0, int y1, uint32_t *rad, void *scratch)
{
    int x = 0, y = 0, s = fx->samples, a = 0, c = 0;
    uint64_t *sum = (uint64_t *)scratch;
    uint32_t *bid = NULL, *biz = NULL;
    if (fx == NULL || rad == NULL || scratch == NULL) {
        return;
    }
    bid = (uint32_t *)(void *)(sum + (3 * (size_t)fx->width));
    biz = bid + fx->sub_w;
    y0 = (y0 < 0) ? 0 : y0;
    for (y = y0; y < y1 && y < fx->height; y++) {
        uint32_t *row = &rad[3 * (size_t)(y - y0) * (size_t)fx->width];
        for (x = 0; x < 3 * fx->width; x++) {
            sum[x] = 0;
        }
        /* the S sample rows of the pixel row, each rasterized once */
        for (a = 0; a < s; a++) {
            int sr = (s * y) + a;
            if (fx->raster) {
                gr__fx_raster_row(fx, sr, bid, biz);
            }
            for (x = 0; x < fx->sub_w; x++) {
                fx_parts o;
                uint32_t v[3];
                radiance_parts(fx, x, sr, fx->raster ? bid[x] : 0xffffffffu, &o);
                pick(fx, &o, v);
                for (c = 0; c < 3; c++) {
                    sum[(3 * (x / s)) + c] += v[c];
                }
            }
        }
        for (x = 0; x < 3 * fx->width; x++) {
            row[x] = (s == 1) ? (uint32_t)sum[x]
                              : (uint32_t)((sum[x] + ((uint64_t)(s * s) / 2)) / (uint64_t)(s * s));
        }
    }
}

/* ---- tone mapping ---- */

void gr_fx_tonemap(const gr_fx *fx, const uint32_t *rad, size_t n, uint8_t *out)
{
    size_t i = 0;
    for (i = 0; fx != NULL && rad != NULL && out != NULL && i < n; i++) {
        uint32_t v = rad[i];
        int lo = 0, hi = 255; /* the count of thresholds <= v is in [lo, hi] */
        while (lo < hi) {
            int mid = (lo + hi + 1) / 2;
            if (fx->tone_at[mid - 1] <= v) {
                lo = mid;
            } else {
                hi = mid - 1;
            }
        }
        out[i] = (uint8_t)lo;
    }
}

int32_t gr_fx_auto_stops(const gr_fx *fx, const uint32_t *rad, size_t n_px)
{
    int64_t sum = 0, s = 0;
    size_t i = 0, count = 0;
    for (i = 0; fx != NULL && rad != NULL && i < n_px; i++) {
        const uint32_t *p = &rad[3 * i];
        /* Rec. 709 luminance, weights in Q16.16 summing to 1 */
        uint64_t y = ((uint64_t)p[0] * 13933u) + ((uint64_t)p[1] * 46871u) + ((uint64_t)p[2] * 4732u);
        if (y == 0) {
            continue;
        }
        sum += gr__fx_log2(y, 16 + fx->rs);
        count++;
    }
    if (count == 0) {
        return 0;
    }
    /* log2(0.18) in Q16.16 */
    s = -162131 - (sum / (int64_t)count);
    if (s > 64 * FX_ONE) {
        s = 64 * FX_ONE;
    } else if (s < -64 * FX_ONE) {
        s = -64 * FX_ONE;
    }
    return (int32_t)s;
}

void gr_fx_set_stops(gr_fx *fx, int32_t stops)
{
    /* threshold at 0 stops times 2^-stops = 2^-f 2^-n, f in [0, 1) */
    int32_t n = (int32_t)fx_sar(stops, 16);
    uint32_t f = (uint32_t)(stops - (n * FX_ONE)), m = gr__fx_exp2_neg(f);
    int k = 0;
    for (k = 0; fx != NULL && k < 255; k++) {
        uint64_t t = fx->tone0[k], v = 0;
        /* t < 2^62 / 2^30 keeps the product in range: reduce first */
        int sh = 30 + n;
        while (t >= ((uint64_t)1 << 33)) {
            t >>= 1;
            sh--;
        }
        v = t * m;
        if (sh >= 64) {
            v = 0;
        } else if (sh >= 0) {
            v >>= sh;
        } else {
            v = (v != 0 && (-sh >= 32 || (v >> (64 + sh)) != 0)) ? 0xffffffffu : (v << -sh);
        }
        fx->tone_at[k] = fx_sat32(v);
    }
}
