/*
 * geom_int.h - helpers shared inside src/geom (not part of the public API):
 * the per-ray setup and the per-triangle test of the watertight
 * ray/triangle intersection (Woop, Benthin and Wald 2013; the algorithm, its
 * watertightness argument and our zero-is-inside rule are described at the
 * top of mesh.c).
 *
 * Why a header of static inline functions: the exhaustive loops (mesh.c)
 * and the BVH (bvh.c) must run exactly the same float operations in the
 * same order, so that the BVH returns the same bits of t, u, v and the
 * same triangle as its test oracle. One definition, inlined into both
 * inner loops, guarantees that without a call per triangle.
 */
#ifndef GROTTO_GEOM_INT_H
#define GROTTO_GEOM_INT_H

#include "grotto/geom.h"

/* GR__HOT_INLINE: inlined always (gcc and clang), for the per-triangle
 * test in the BVH's traversal loops (and the exhaustive loops, which
 * must run the same arithmetic anyway): gcc otherwise keeps it out of
 * line once it has several callers, and a profile of the BVH's any-hit
 * found a fifth of its samples in the call. Inlining changes no result:
 * -ffp-contract=off keeps every operation as written. Elsewhere a plain
 * inline hint. */
#if defined(__GNUC__) || defined(__clang__)
#define GR__HOT_INLINE __inline__ __attribute__((always_inline))
#else
#define GR__HOT_INLINE GR_INLINE
#endif

/* The per-ray part of the transform, computed once per ray and shared by
 * every triangle of a loop. The paper also swaps kx and ky when
 * dir[kz] < 0 to keep the winding; that flips the signs of U, V, W, T and
 * det together, exactly (a - b is exactly -(b - a)), which changes nothing
 * for a double-sided test, so it is left out. */
typedef struct gr__ray_setup {
    int kz;             /* 0, 1, 2: kx = kz + 1, ky = kz + 2 (mod 3) */
    gr_real sx, sy, sz; /* the shear */
    gr_real dx, dy, dz; /* the direction, permuted (for the hit-point check) */
    gr_real ox, oy, oz; /* the origin, permuted */
    gr_real tmin, tmax;
} gr__ray_setup;

static GR_INLINE int gr__finite(gr_real x)
{
    /* x - x is 0 for a finite x and NaN for an infinite or NaN one; no libm
     * and no call. */
    return (x - x) == GR_R(0.0);
}

/* The direction part of the setup (kz and the shear). Returns 0 when the
 * direction can hit nothing (zero, infinite or NaN). */
static GR_INLINE int gr__setup_dir(gr_vec3 d, gr__ray_setup *rs)
{
    gr_real ax, ay, az, dx, dy, dz;
    if (!gr__finite(d.x) || !gr__finite(d.y) || !gr__finite(d.z)) {
        return 0;
    }
    ax = gr_absr(d.x);
    ay = gr_absr(d.y);
    az = gr_absr(d.z);
    if (ax >= ay && ax >= az) {
        rs->kz = 0;
        dx = d.y; dy = d.z; dz = d.x;
    } else if (ay >= az) {
        rs->kz = 1;
        dx = d.z; dy = d.x; dz = d.y;
    } else {
        rs->kz = 2;
        dx = d.x; dy = d.y; dz = d.z;
    }
    if (dz == GR_R(0.0)) {
        return 0; /* the largest component is zero: a zero direction */
    }
    rs->dx = dx;
    rs->dy = dy;
    rs->dz = dz;
    rs->sx = dx / dz;
    rs->sy = dy / dz;
    rs->sz = GR_R(1.0) / dz;
    return 1;
}

/* The origin part of the setup (after gr__setup_dir, which set kz).
 * Returns 0 when the origin is not finite. */
static GR_INLINE int gr__setup_org(gr_vec3 o, gr__ray_setup *rs)
{
    if (!gr__finite(o.x) || !gr__finite(o.y) || !gr__finite(o.z)) {
        return 0;
    }
    if (rs->kz == 0) {
        rs->ox = o.y; rs->oy = o.z; rs->oz = o.x;
    } else if (rs->kz == 1) {
        rs->ox = o.z; rs->oy = o.x; rs->oz = o.y;
    } else {
        rs->ox = o.x; rs->oy = o.y; rs->oz = o.z;
    }
    return 1;
}

/* The whole per-ray setup. Returns 0 when the ray can hit nothing (bad
 * direction or origin). */
static GR_INLINE int gr__setup_ray(const gr_ray *ray, gr__ray_setup *rs)
{
    if (!gr__setup_dir(ray->dir, rs) || !gr__setup_org(ray->org, rs)) {
        return 0;
    }
    rs->tmin = ray->tmin;
    rs->tmax = ray->tmax;
    return 1;
}

/* The per-triangle test on vertices already permuted to (kx, ky, kz).
 * Returns 1 with *t, *u, *v when the triangle is hit with t in
 * [rs->tmin, tmax]; u and v are the barycentrics of vertices 1 and 2.
 * tmax is an argument (not rs->tmax) so a closest-hit loop can shrink it;
 * the computed t never depends on it, only the acceptance does.
 *
 * What a caller culling by bounding boxes may rely on (bvh.c does): the
 * point o + t d of a reported hit lies in the triangle's bounding box
 * grown by 2^-18 of the largest origin-relative vertex coordinate (plus
 * the few ulps of rounding in that check), because the last check below
 * rejects anything else. */
static GR__HOT_INLINE int gr__tri_test(const gr__ray_setup *rs, gr_real pax, gr_real pay,
                                       gr_real paz, gr_real pbx, gr_real pby, gr_real pbz,
                                       gr_real pcx, gr_real pcy, gr_real pcz, gr_real tmax,
                                       gr_real *t_out, gr_real *u_out, gr_real *v_out)
{
    gr_real az = paz - rs->oz;
    gr_real bz = pbz - rs->oz;
    gr_real cz = pcz - rs->oz;
    gr_real ax = (pax - rs->ox) - (rs->sx * az);
    gr_real ay = (pay - rs->oy) - (rs->sy * az);
    gr_real bx = (pbx - rs->ox) - (rs->sx * bz);
    gr_real by = (pby - rs->oy) - (rs->sy * bz);
    gr_real cx = (pcx - rs->ox) - (rs->sx * cz);
    gr_real cy = (pcy - rs->oy) - (rs->sy * cz);
    gr_real eu = (cx * by) - (cy * bx);
    gr_real ev = (ax * cy) - (ay * cx);
    gr_real ew, det, tt, t, inv;
    /* Early out on the first two edges: opposite strict signs is a miss
     * whatever the third is; this rejects most triangles of a mesh before
     * the third edge is computed. */
    if ((eu < GR_R(0.0) && ev > GR_R(0.0)) || (eu > GR_R(0.0) && ev < GR_R(0.0))) {
        return 0;
    }
    ew = (bx * ay) - (by * ax);
    /* Zero counts as inside on either side (see the comment of mesh.c). */
    if ((eu < GR_R(0.0) || ev < GR_R(0.0) || ew < GR_R(0.0))
        && (eu > GR_R(0.0) || ev > GR_R(0.0) || ew > GR_R(0.0))) {
        return 0;
    }
    det = eu + ev + ew;
    if (det == GR_R(0.0)) {
        return 0;
    }
    tt = (eu * (rs->sz * az)) + (ev * (rs->sz * bz)) + (ew * (rs->sz * cz));
    inv = GR_R(1.0) / det;
    t = tt * inv;
    /* Written so that a NaN t (from a NaN vertex or bound) fails. */
    if (!(t >= rs->tmin && t <= tmax)) {
        return 0;
    }
    /* The hit point must lie in the triangle's box, grown by 2^-18 of the
     * vertices' largest distance from the origin (the "why" is in the
     * comment above). Rounding lets the edge values of a nearly degenerate
     * triangle, or of one seen exactly edge on, round to zero with no
     * regard to the distance, which would report hits far out along the
     * triangle's line; a true hit is within a few ulps of the box. The
     * check is in origin-relative coordinates, which the shear computed
     * already. Written so that a NaN or infinite point fails. */
    {
        gr_real rax = pax - rs->ox, ray = pay - rs->oy;
        gr_real rbx = pbx - rs->ox, rby = pby - rs->oy;
        gr_real rcx = pcx - rs->ox, rcy = pcy - rs->oy;
        gr_real hx = t * rs->dx, hy = t * rs->dy, hz = t * rs->dz;
        gr_real lx = gr_minr(rax, gr_minr(rbx, rcx)), ux = gr_maxr(rax, gr_maxr(rbx, rcx));
        gr_real ly = gr_minr(ray, gr_minr(rby, rcy)), uy = gr_maxr(ray, gr_maxr(rby, rcy));
        gr_real lz = gr_minr(az, gr_minr(bz, cz)), uz = gr_maxr(az, gr_maxr(bz, cz));
        gr_real r = gr_maxr(gr_maxr(gr_maxr(-lx, ux), gr_maxr(-ly, uy)), gr_maxr(-lz, uz));
        gr_real mg = r * GR_R(3.814697265625e-6); /* 2^-18 */
        if (!(hx >= lx - mg && hx <= ux + mg && hy >= ly - mg && hy <= uy + mg && hz >= lz - mg
              && hz <= uz + mg)) {
            return 0;
        }
    }
    *t_out = t;
    *u_out = ev * inv;
    *v_out = ew * inv;
    return 1;
}

#endif /* GROTTO_GEOM_INT_H */
