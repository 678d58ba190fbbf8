/*
 * fx_int.h - what the files of fixed/ share (not installed): the integer
 * helpers of the per-frame path.
 *
 * C99 leaves a right shift of a negative number implementation-defined and
 * a left shift of one undefined, so every signed shift goes through fx_sar
 * (floor, as an arithmetic shift) or a multiplication by a power of two.
 */
#ifndef GROTTO_FX_INT_H
#define GROTTO_FX_INT_H

#include "grotto/fixed.h"

#define FX_ONE 65536            /* 1 in Q16.16 */
#define FX_ONE30 1073741824u    /* 1 in Q2.30 */
#define FX_FAR 2000000000       /* Q16.16: "infinite" ray length (30 km) */
#define FX_EPS 66               /* Q16.16: 1 mm, ray origins off surfaces */

/* v / 2^s rounded toward minus infinity (0 <= s < 63). */
static GR_INLINE int64_t fx_sar(int64_t v, int s)
{
    return (v >= 0) ? (v >> s) : ~((~v) >> s);
}

/* v / 2^s rounded to nearest (0 < s < 63). */
static GR_INLINE int64_t fx_rsh(int64_t v, int s)
{
    return fx_sar(v + ((int64_t)1 << (s - 1)), s);
}

/* v * 2^s, s in [0, 62], for |v| small enough (the callers' ranges). */
static GR_INLINE int64_t fx_lsh(int64_t v, int s)
{
    return v * ((int64_t)1 << s);
}

/* Q16.16 product, rounded. */
static GR_INLINE int32_t fx_mul(int32_t a, int32_t b)
{
    return (int32_t)fx_rsh((int64_t)a * (int64_t)b, 16);
}

/* An unsigned Q2.30 factor times v, rounded. */
static GR_INLINE uint32_t fx_mul30u(uint32_t v, uint32_t f)
{
    return (uint32_t)((((uint64_t)v * (uint64_t)f) + (1u << 29)) >> 30);
}

static GR_INLINE int32_t fx_dot(const int32_t *a, const int32_t *b)
{
    return (int32_t)fx_rsh(((int64_t)a[0] * b[0]) + ((int64_t)a[1] * b[1]) + ((int64_t)a[2] * b[2]),
                           16);
}

static GR_INLINE uint32_t fx_addsat(uint32_t a, uint32_t b)
{
    return (a > 0xffffffffu - b) ? 0xffffffffu : a + b;
}

static GR_INLINE uint32_t fx_sat32(uint64_t v)
{
    return (v > 0xffffffffu) ? 0xffffffffu : (uint32_t)v;
}

/* Leading zeros of a 64-bit value (64 for 0). */
int gr__fx_clz64(uint64_t v);
/* floor(sqrt(v)). */
uint32_t gr__fx_isqrt64(uint64_t v);
/* num / den in Q16.16 (num and den in any common scale), rounded toward
 * zero, saturated to +-(2^31 - 1); den != 0. */
int32_t gr__fx_div(int64_t num, int64_t den);
/* e^-x for x >= 0 in Q16.16, as Q2.30. */
uint32_t gr__fx_exp_neg(int32_t x);
/* sin of an angle in turns (Q0.32), Q2.30; cos is sin a quarter on. */
int32_t gr__fx_sin(uint32_t turn);
/* 2^-y for y >= 0 in Q16.16, as Q2.30. */
uint32_t gr__fx_exp2_neg(uint32_t y);
/* 2^x for x in Q16.16 (x < 15), as Q16.16, saturated. */
uint32_t gr__fx_exp2(int32_t x);
/* log2(v * 2^-sh) in Q16.16, v > 0. */
int32_t gr__fx_log2(uint64_t v, int sh);
/* v (3, Q16.16) scaled to unit length in place; 0 if v is zero. */
int gr__fx_normalize(int32_t *v);

/* A value m * 2^e for the few products whose factors' scales differ by
 * many stops (a pixel's sums times fields times radiance). */
typedef struct fx_xf {
    int64_t m;
    int e;
} fx_xf;

static GR_INLINE fx_xf fx_xf_of(int64_t m, int e)
{
    fx_xf r;
    r.m = m;
    r.e = e;
    return r;
}

/* a * (b 2^be): both reduced below 2^31 first, so the product fits. */
fx_xf gr__fx_xf_mul(fx_xf a, int64_t b, int be);
/* a as radiance, in units of 2^-rs: rounded, clamped to [0, 2^32 - 1]. */
uint32_t gr__fx_xf_rad(fx_xf a, int rs);

/* ---- the BVH (fixed/bvh.c) ---- */

typedef struct fx_ray {
    int32_t o[3], d[3];   /* Q16.16, d unit */
    int64_t inv[3];       /* 1 / d, Q16.16 (saturated) */
    int32_t tmax;         /* Q16.16 */
} fx_ray;

typedef struct fx_hit {
    int32_t t, u, v; /* Q16.16 */
    uint32_t prim;
} fx_hit;

void gr__fx_ray(fx_ray *r, const int32_t *o, const int32_t *d, int32_t tmax);
int gr__fx_closest(const gr_fx_bvh *b, const fx_ray *r, fx_hit *h);
int gr__fx_occluded(const gr_fx_bvh *b, const fx_ray *r);
/* Ray against one triangle: 1 with its t in (0, tmax), u, v. */
int gr__fx_tri_hit(const gr_fx_tri *t, const fx_ray *r, int32_t tmax, fx_hit *h);
/* Builds the tree over n triangles already in tris (reordered) into nodes
 * (2 n - 1 at most); perm: n scratch words. Returns the node count. */
uint32_t gr__fx_bvh_build(gr_fx_tri *tris, uint32_t n, gr_fx_node *nodes, uint32_t *perm);

/* ---- the rasterizer (fixed/raster.c) ---- */

/* Camera space of every vertex into cam (3 a vertex), each triangle's
 * polygon into rt; 0 if one lies past the guard band. */
int gr__fx_raster_setup(gr_fx *fx, int32_t *cam, gr_fx_rtri *rt);
/* Sample row row: per sample the nearest triangle (bid; 0xffffffff none)
 * and its depth key (biz). */
void gr__fx_raster_row(const gr_fx *fx, int row, uint32_t *bid, uint32_t *biz);

#endif
