/*
 * envmap.c - lookups in an equirectangular (latitude-longitude) environment
 * map with the convention of grotto/sky.h.
 *
 * Algorithm: direction -> (u, v) by u = (atan2(d.x, -d.z) + pi) / (2 pi),
 * v = acos(d.y) / pi; texel coordinates x = u W, y = v H with row 0 at the
 * zenith; bilinear interpolation between the four nearest texel centres
 * (centre of texel (c, r) at (c + 0.5, r + 0.5)). Columns wrap around (the
 * map is periodic in azimuth, so the seam at u = 0 = 1 is continuous); rows
 * clamp (above the centre of the first row and below that of the last the
 * value is the row's own, interpolated only along u).
 *
 * Invariants: gr_envmap_uv returns u, v in [0, 1]; gr_envmap_lookup
 * returns a convex combination of at most four texels, or black for a
 * zero, infinite or NaN direction or an empty map. Texel indices are
 * always in range, whatever d is.
 *
 * Determinism: float only, +, -, *, /, gr_sqrtf, gr_atan2f, gr_acosf and
 * gr_floorf, so the same bits everywhere. Read-only; thread-safe.
 */
#include "grotto/sky.h"

void gr_envmap_uv(gr_vec3 d, gr_real *u, gr_real *v)
{
    gr_real uu = (gr_atan2f(d.x, -d.z) + GR_PIF) * (GR_R(0.5) / GR_PIF);
    gr_real vv = gr_acosf(gr_clampr(d.y, GR_R(-1.0), GR_R(1.0))) * (GR_R(1.0) / GR_PIF);
    /* Clamped because the float pi and rounding can leave a hair outside.
     * A NaN direction gives NaN, which a clamp passes through, so it is
     * mapped to 0 explicitly to keep the [0, 1] promise. */
    *u = (uu == uu) ? gr_clampr(uu, GR_R(0.0), GR_R(1.0)) : GR_R(0.0);
    *v = (vv == vv) ? gr_clampr(vv, GR_R(0.0), GR_R(1.0)) : GR_R(0.0);
}

static const float *texel(const gr_envmap *map, int c, int r)
{
    return map->rgb + (3 * ((size_t)r * (size_t)map->width + (size_t)c));
}

gr_vec3 gr_envmap_lookup(const gr_envmap *map, gr_vec3 d)
{
    gr_vec3 black = gr_v3(GR_R(0.0), GR_R(0.0), GR_R(0.0));
    gr_real l2, u, v, x, y, fx, fy, w00, w10, w01, w11;
    int W, H, c0, c1, r0, r1, k;
    const float *t00, *t10, *t01, *t11;
    gr_real out[3];

    if (map == NULL || map->rgb == NULL || map->width < 1 || map->height < 1) {
        return black;
    }
    l2 = gr_v3_dot(d, d);
    if (!(l2 > GR_R(0.0)) || !gr_isfinitef(l2)) {
        return black;
    }
    d = gr_v3_scale(d, GR_R(1.0) / gr_sqrtf(l2));
    gr_envmap_uv(d, &u, &v);

    W = map->width;
    H = map->height;
    /* Distance from the centre of texel 0: texel centres sit at integers. */
    x = (u * (gr_real)W) - GR_R(0.5);
    y = (v * (gr_real)H) - GR_R(0.5);
    fx = gr_floorf(x);
    fy = gr_floorf(y);
    c0 = (int)fx;
    r0 = (int)fy;
    fx = x - fx;
    fy = y - fy;
    /* x in [-0.5, W - 0.5], so c0 in [-1, W - 1]: one wrap step suffices;
     * c0 = W - 1 + 1 wraps c1 to 0. */
    if (c0 < 0) {
        c0 += W;
    }
    if (c0 >= W) {
        c0 -= W;
    }
    c1 = (c0 + 1 < W) ? c0 + 1 : 0;
    r1 = r0 + 1;
    r0 = (r0 < 0) ? 0 : ((r0 > H - 1) ? H - 1 : r0);
    r1 = (r1 < 0) ? 0 : ((r1 > H - 1) ? H - 1 : r1);

    w00 = (GR_R(1.0) - fx) * (GR_R(1.0) - fy);
    w10 = fx * (GR_R(1.0) - fy);
    w01 = (GR_R(1.0) - fx) * fy;
    w11 = fx * fy;
    t00 = texel(map, c0, r0);
    t10 = texel(map, c1, r0);
    t01 = texel(map, c0, r1);
    t11 = texel(map, c1, r1);
    for (k = 0; k < 3; k++) {
        out[k] = (w00 * t00[k]) + (w10 * t10[k]) + (w01 * t01[k]) + (w11 * t11[k]);
    }
    return gr_v3(out[0], out[1], out[2]);
}
