/*
 * bvh_simd.h - the SIMD build's per-ray setup, box test and triangle test
 * (GR_SIMD=1, make SIMD=1; x86-64 SSE intrinsics, with AVX's permutevar
 * and SSE4.1's blends in the setup; compiled with -mavx2, which also gives
 * the VEX encoding). Included by bvh.c only, after its types; not a public
 * header.
 *
 * Same results as the portable loops, bit for bit, because every lane runs
 * exactly the float operations of the scalar code in the same order:
 * _mm_add/sub/mul/div_ps are the IEEE operations of C's + - * / on floats
 * (no reciprocal estimates, no fused multiply-add: the build has no -mfma
 * and keeps -ffp-contract=off), _mm_min_ps(a, b) is (a < b) ? a : b and
 * _mm_max_ps(a, b) is (a > b) ? a : b, gr_minr and gr_maxr exactly, NaN
 * included (both give b), and the ordered compares are false on NaN like
 * C's < <= > >=. The tests build with SIMD=1 and compare against the
 * exhaustive loops, which are always scalar.
 */
#ifndef GROTTO_BVH_SIMD_H
#define GROTTO_BVH_SIMD_H

#if !defined(__SSE2__) || !defined(__AVX__)
#error "GR_SIMD=1 needs x86-64 with AVX (the Makefile passes -mavx2)"
#endif
#include <immintrin.h> /* SSE2, and AVX's permutevar and SSE4.1's blends (-mavx2) */

/* A ray's setup broadcast to 4 lanes, once per traversal. */
typedef struct simd_ray {
    __m128 ox, oy, oz, sx, sy, sz, dx, dy, dz; /* the triangle test's (permuted) */
    __m128 tmin, tmax;
    __m128 on[3], of[3], inv[3];  /* the box test's, per world axis */
    int near_off[3], far_off[3];
} simd_ray;

static GR__HOT_INLINE void simd_ray_init(simd_ray *s, const bvh_ray *br,
                                          const gr__ray_setup *rs)
{
    int a;
    s->ox = _mm_set1_ps(rs->ox);
    s->oy = _mm_set1_ps(rs->oy);
    s->oz = _mm_set1_ps(rs->oz);
    s->sx = _mm_set1_ps(rs->sx);
    s->sy = _mm_set1_ps(rs->sy);
    s->sz = _mm_set1_ps(rs->sz);
    s->dx = _mm_set1_ps(rs->dx);
    s->dy = _mm_set1_ps(rs->dy);
    s->dz = _mm_set1_ps(rs->dz);
    s->tmin = _mm_set1_ps(rs->tmin);
    s->tmax = _mm_set1_ps(rs->tmax);
    for (a = 0; a < 3; a++) {
        s->on[a] = _mm_set1_ps(br->o_near[a]);
        s->of[a] = _mm_set1_ps(br->o_far[a]);
        s->inv[a] = _mm_set1_ps(br->inv[a]);
        s->near_off[a] = br->near_off[a];
        s->far_off[a] = br->far_off[a];
    }
}

/* setup_box_dir of bvh.c on 4 lanes (lane 3 is padding): the same
 * values, bit for bit, from the same IEEE operations. The five divisions
 * (1 / d per world axis, d[kx] / d[kz] and d[ky] / d[kz]) are two vector
 * divides, and nothing branches on the direction's signs or on which axis
 * dominates, so a stream of rays in every direction (the precompute's air
 * segments) pays no mispredictions here. The scalar form spent about a
 * sixth of an air segment's any-hit in this setup (docs/bench.md). */
static GR__HOT_INLINE int simd_setup_dir(bvh_ray *br, gr_vec3 d)
{
    /* (kx, ky, kz, pad) per kz: gr__setup_dir's permutation. */
    static const int perm[3][4] = {{1, 2, 0, 3}, {2, 0, 1, 3}, {0, 1, 2, 3}};
    const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(GR_R(1.0));
    __m128 dv = _mm_setr_ps(d.x, d.y, d.z, GR_R(1.0));
    __m128 p, s, inv, neg;
    gr_real ax, ay, az, l[4];
    int kz, sgn, c0, c1;
    /* Finite: d - d is 0 in every lane (lane 3 is 1 - 1). */
    if (_mm_movemask_ps(_mm_cmpeq_ps(_mm_sub_ps(dv, dv), zero)) != 15) {
        return 0;
    }
    /* The dominant axis by gr__setup_dir's comparisons, ties alike. */
    ax = gr_absr(d.x);
    ay = gr_absr(d.y);
    az = gr_absr(d.z);
    c0 = (ax >= ay) & (ax >= az);
    c1 = ay >= az;
    kz = (1 - c0) * (2 - c1);
    p = _mm_permutevar_ps(dv, _mm_loadu_si128((const __m128i *)perm[kz]));
    if (_mm_cvtss_f32(_mm_shuffle_ps(p, p, 0xaa)) == GR_R(0.0)) {
        return 0; /* the largest component is zero: a zero direction */
    }
    /* (d[kx], d[ky], 1, 1) / d[kz]: sx, sy, sz; and 1 / d per axis. */
    s = _mm_div_ps(_mm_blend_ps(p, one, 12), _mm_shuffle_ps(p, p, 0xaa));
    inv = _mm_div_ps(one, dv);
    _mm_storeu_ps(l, p);
    br->rs.kz = kz;
    br->rs.dx = l[0];
    br->rs.dy = l[1];
    br->rs.dz = l[2];
    _mm_storeu_ps(l, s);
    br->rs.sx = l[0];
    br->rs.sy = l[1];
    br->rs.sz = l[2];
    br->kx = perm[kz][0];
    br->ky = perm[kz][1];
    br->kz = kz;
    _mm_storeu_ps(br->inv, inv);
    /* 1 / -0 is -inf: negative, as in the scalar form. */
    neg = _mm_cmplt_ps(inv, zero);
    sgn = _mm_movemask_ps(neg) & 7;
    br->octant = sgn;
    br->near_off[0] = (sgn & 1) << 2;
    br->far_off[0] = 4 - br->near_off[0];
    br->near_off[1] = 8 + ((sgn & 2) << 1);
    br->far_off[1] = 20 - br->near_off[1];
    br->near_off[2] = 16 + (sgn & 4);
    br->far_off[2] = 36 - br->near_off[2];
    /* inv_overflows per lane: d != 0 and 1 / d not finite. */
    br->brute = (_mm_movemask_ps(_mm_andnot_ps(_mm_cmpeq_ps(_mm_sub_ps(inv, inv), zero),
                                               _mm_cmpneq_ps(dv, zero)))
                 & 7)
                != 0;
    return 1;
}

/* setup_box_org of bvh.c on 4 lanes, after simd_setup_dir: the margin,
 * the shifted origins and t_exit with the same operations, the plane
 * choice by the sign mask instead of a branch per axis. */
static GR__HOT_INLINE int simd_setup_org(bvh_ray *br, const gr_bvh *bvh, gr_vec3 o)
{
    const __m128 zero = _mm_setzero_ps(), sign = _mm_set1_ps(GR_R(-0.0));
    const gr_real *lo = bvh->root_lo, *hi = bvh->root_hi;
    /* Lane 3 repeats lane 0, so the maxima below may take all four. */
    __m128 ov = _mm_setr_ps(o.x, o.y, o.z, o.x);
    __m128 lv = _mm_setr_ps(lo[0], lo[1], lo[2], lo[0]);
    __m128 hv = _mm_setr_ps(hi[0], hi[1], hi[2], hi[0]);
    __m128 inv = _mm_loadu_ps(br->inv), neg, r, om, mv, t, e;
    gr_real m;
    if (_mm_movemask_ps(_mm_cmpeq_ps(_mm_sub_ps(ov, ov), zero)) != 15) {
        return 0;
    }
    _mm_storeu_ps(br->org, ov);
    /* Maxima of non-negative numbers (|x| by clearing the sign), so the
     * order changes nothing. */
    r = _mm_max_ps(_mm_andnot_ps(sign, _mm_sub_ps(lv, ov)), _mm_andnot_ps(sign, _mm_sub_ps(hv, ov)));
    om = _mm_andnot_ps(sign, ov);
    r = _mm_max_ps(r, _mm_shuffle_ps(r, r, 0x4e));
    om = _mm_max_ps(om, _mm_shuffle_ps(om, om, 0x4e));
    r = _mm_max_ss(r, _mm_shuffle_ps(r, r, 0xb1));
    om = _mm_max_ss(om, _mm_shuffle_ps(om, om, 0xb1));
    m = ((_mm_cvtss_f32(r) + _mm_cvtss_f32(om)) * GR_R(1.52587890625e-5)) + (FLT_MIN * GR_R(1024.0));
    /* +-m per axis: +m where the direction is not negative. o + (-m) is
     * o - m exactly (IEEE subtraction is the addition of the negation). */
    neg = _mm_cmplt_ps(inv, zero);
    mv = _mm_xor_ps(_mm_set1_ps(m), _mm_and_ps(neg, sign));
    _mm_storeu_ps(br->o_near, _mm_add_ps(ov, mv));
    _mm_storeu_ps(br->o_far, _mm_sub_ps(ov, mv));
    /* t_exit: the exit plane's t per axis, then (t < e) ? t : e in axis
     * order from FLT_MAX (min_ss is exactly that, NaN included). */
    t = _mm_mul_ps(_mm_sub_ps(_mm_blendv_ps(hv, lv, neg), ov), inv);
    e = _mm_min_ss(t, _mm_set_ss(FLT_MAX));
    e = _mm_min_ss(_mm_shuffle_ps(t, t, 0x55), e);
    e = _mm_min_ss(_mm_shuffle_ps(t, t, 0xaa), e);
    br->t_exit = _mm_cvtss_f32(e);
    return 1;
}

/* The closest hit's shrunk bound, for the box tests that follow. */
static GR__HOT_INLINE void simd_ray_tmax(simd_ray *s, gr_real tmax) { s->tmax = _mm_set1_ps(tmax); }

/* A hint to load a pushed child's memory (its node, or its leaf's first
 * triangles) while the nearer children are traversed: the closest hit
 * visits most of what it pushes, and about a tenth of its time went to
 * waiting for those loads; 1.02-1.05x on the rough cave's air segments
 * (docs/bench.md). Not used by the any-hit, which mostly stops before it
 * pops (no gain measured there). Only a hint: no result depends on it. */
static GR__HOT_INLINE void prefetch_ref(const node *nodes, const tri *tris, uint32_t ref)
{
    const char *p = ((ref & CHILD_LEAF) == 0) ? (const char *)&nodes[ref]
                                              : (const char *)&tris[ref & ~CHILD_LEAF];
    _mm_prefetch(p, _MM_HINT_T0);
    _mm_prefetch(p + 64, _MM_HINT_T0);
}

/* box4 of bvh.c on 4 lanes: the same slab test, the same operations per
 * child, the mask by movemask instead of four flags. */
static GR__HOT_INLINE int simd_box4(const simd_ray *s, const gr_real *b, gr_real *tn)
{
    __m128 a0 = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(b + s->near_off[0]), s->on[0]), s->inv[0]);
    __m128 b0 = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(b + s->far_off[0]), s->of[0]), s->inv[0]);
    __m128 a1 = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(b + s->near_off[1]), s->on[1]), s->inv[1]);
    __m128 b1 = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(b + s->far_off[1]), s->of[1]), s->inv[1]);
    __m128 a2 = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(b + s->near_off[2]), s->on[2]), s->inv[2]);
    __m128 b2 = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(b + s->far_off[2]), s->of[2]), s->inv[2]);
    __m128 t0 = _mm_max_ps(a0, s->tmin);
    __m128 t1 = _mm_min_ps(b0, s->tmax);
    __m128 u = _mm_max_ps(a2, a1);
    __m128 w = _mm_min_ps(b2, b1);
    t0 = _mm_max_ps(u, t0);
    t1 = _mm_min_ps(w, t1);
    _mm_storeu_ps(tn, t0);
    return _mm_movemask_ps(_mm_cmple_ps(t0, t1));
}

/* gr__tri_test on up to 4 triangles of a leaf at once, one per lane.
 * tr: the first; *n_out: how many were tested (up to and including the
 * leaf's last, at most 4; the lanes past it repeat it and are masked
 * off). The stored triangles are 40-byte records (vertex floats, then the
 * index), so each lane's nine floats are two 4-float loads and one
 * scalar, turned into nine rows of 4 lanes by the usual 4x4 transposes;
 * kx, ky, kz pick the rows (constants after inlining). Returns the mask
 * of lanes hit with t in [tmin, tmax]; with want_tuv, their t, u, v in
 * t4, u4, v4. The scalar test's early outs are left out: they only skip
 * work (its first edge check implies its second), so the lanes accepted
 * are the same. */
static GR__HOT_INLINE int simd_tris(const simd_ray *s, const tri *tr, int kx, int ky, int kz,
                                    gr_real tmax, int want_tuv, int *n_out, gr_real *t4,
                                    gr_real *u4, gr_real *v4)
{
    const __m128 zero = _mm_setzero_ps();
    const tri *t1, *t2, *t3;
    __m128 rw[9], x0, x1, x2, x3;
    __m128 pax, pay, paz, pbx, pby, pbz, pcx, pcy, pcz;
    __m128 az, bz, cz, rax, ray, rbx, rby, rcx, rcy, ax, ay, bx, by, cx, cy, eu, ev, ew, neg, pos;
    __m128 det, tt, inv, t, ok, sgn, hx, hy, hz, lx, ux, ly, uy, lz, uz, r, mg;
    int n = 1, m;
    /* The leaf's triangles in this pass; lanes past its last repeat it. */
    t1 = t2 = t3 = tr;
    if ((tr[0].prim & TRI_LAST) == 0) {
        t1 = t2 = t3 = tr + 1;
        n = 2;
        if ((tr[1].prim & TRI_LAST) == 0) {
            t2 = t3 = tr + 2;
            n = 3;
            if ((tr[2].prim & TRI_LAST) == 0) {
                t3 = tr + 3;
                n = 4;
            }
        }
    }
    *n_out = n;
    x0 = _mm_unpacklo_ps(_mm_loadu_ps(tr->v), _mm_loadu_ps(t1->v));
    x1 = _mm_unpacklo_ps(_mm_loadu_ps(t2->v), _mm_loadu_ps(t3->v));
    x2 = _mm_unpackhi_ps(_mm_loadu_ps(tr->v), _mm_loadu_ps(t1->v));
    x3 = _mm_unpackhi_ps(_mm_loadu_ps(t2->v), _mm_loadu_ps(t3->v));
    rw[0] = _mm_movelh_ps(x0, x1);
    rw[1] = _mm_movehl_ps(x1, x0);
    rw[2] = _mm_movelh_ps(x2, x3);
    rw[3] = _mm_movehl_ps(x3, x2);
    x0 = _mm_unpacklo_ps(_mm_loadu_ps(tr->v + 4), _mm_loadu_ps(t1->v + 4));
    x1 = _mm_unpacklo_ps(_mm_loadu_ps(t2->v + 4), _mm_loadu_ps(t3->v + 4));
    x2 = _mm_unpackhi_ps(_mm_loadu_ps(tr->v + 4), _mm_loadu_ps(t1->v + 4));
    x3 = _mm_unpackhi_ps(_mm_loadu_ps(t2->v + 4), _mm_loadu_ps(t3->v + 4));
    rw[4] = _mm_movelh_ps(x0, x1);
    rw[5] = _mm_movehl_ps(x1, x0);
    rw[6] = _mm_movelh_ps(x2, x3);
    rw[7] = _mm_movehl_ps(x3, x2);
    rw[8] = _mm_movelh_ps(_mm_unpacklo_ps(_mm_load_ss(tr->v + 8), _mm_load_ss(t1->v + 8)),
                          _mm_unpacklo_ps(_mm_load_ss(t2->v + 8), _mm_load_ss(t3->v + 8)));
    pax = rw[kx];
    pay = rw[ky];
    paz = rw[kz];
    pbx = rw[3 + kx];
    pby = rw[3 + ky];
    pbz = rw[3 + kz];
    pcx = rw[6 + kx];
    pcy = rw[6 + ky];
    pcz = rw[6 + kz];
    az = _mm_sub_ps(paz, s->oz);
    bz = _mm_sub_ps(pbz, s->oz);
    cz = _mm_sub_ps(pcz, s->oz);
    rax = _mm_sub_ps(pax, s->ox);
    ray = _mm_sub_ps(pay, s->oy);
    rbx = _mm_sub_ps(pbx, s->ox);
    rby = _mm_sub_ps(pby, s->oy);
    rcx = _mm_sub_ps(pcx, s->ox);
    rcy = _mm_sub_ps(pcy, s->oy);
    ax = _mm_sub_ps(rax, _mm_mul_ps(s->sx, az));
    ay = _mm_sub_ps(ray, _mm_mul_ps(s->sy, az));
    bx = _mm_sub_ps(rbx, _mm_mul_ps(s->sx, bz));
    by = _mm_sub_ps(rby, _mm_mul_ps(s->sy, bz));
    cx = _mm_sub_ps(rcx, _mm_mul_ps(s->sx, cz));
    cy = _mm_sub_ps(rcy, _mm_mul_ps(s->sy, cz));
    eu = _mm_sub_ps(_mm_mul_ps(cx, by), _mm_mul_ps(cy, bx));
    ev = _mm_sub_ps(_mm_mul_ps(ax, cy), _mm_mul_ps(ay, cx));
    ew = _mm_sub_ps(_mm_mul_ps(bx, ay), _mm_mul_ps(by, ax));
    neg = _mm_or_ps(_mm_or_ps(_mm_cmplt_ps(eu, zero), _mm_cmplt_ps(ev, zero)),
                    _mm_cmplt_ps(ew, zero));
    pos = _mm_or_ps(_mm_or_ps(_mm_cmpgt_ps(eu, zero), _mm_cmpgt_ps(ev, zero)),
                    _mm_cmpgt_ps(ew, zero));
    m = (~_mm_movemask_ps(_mm_and_ps(neg, pos))) & ((1 << n) - 1);
    if (m == 0) {
        return 0; /* edges of both signs in every lane: the common miss */
    }
    det = _mm_add_ps(_mm_add_ps(eu, ev), ew);
    tt = _mm_add_ps(_mm_add_ps(_mm_mul_ps(eu, _mm_mul_ps(s->sz, az)),
                               _mm_mul_ps(ev, _mm_mul_ps(s->sz, bz))),
                    _mm_mul_ps(ew, _mm_mul_ps(s->sz, cz)));
    inv = _mm_div_ps(_mm_set1_ps(GR_R(1.0)), det);
    t = _mm_mul_ps(tt, inv);
    ok = _mm_andnot_ps(_mm_cmpeq_ps(det, zero),
                       _mm_and_ps(_mm_cmpge_ps(t, s->tmin), _mm_cmple_ps(t, _mm_set1_ps(tmax))));
    m &= _mm_movemask_ps(ok);
    if (m == 0) {
        return 0;
    }
    /* The hit point in the triangle's grown box (gr__tri_test says why). */
    sgn = _mm_set1_ps(GR_R(-0.0));
    hx = _mm_mul_ps(t, s->dx);
    hy = _mm_mul_ps(t, s->dy);
    hz = _mm_mul_ps(t, s->dz);
    lx = _mm_min_ps(rax, _mm_min_ps(rbx, rcx));
    ux = _mm_max_ps(rax, _mm_max_ps(rbx, rcx));
    ly = _mm_min_ps(ray, _mm_min_ps(rby, rcy));
    uy = _mm_max_ps(ray, _mm_max_ps(rby, rcy));
    lz = _mm_min_ps(az, _mm_min_ps(bz, cz));
    uz = _mm_max_ps(az, _mm_max_ps(bz, cz));
    r = _mm_max_ps(_mm_max_ps(_mm_max_ps(_mm_xor_ps(lx, sgn), ux),
                              _mm_max_ps(_mm_xor_ps(ly, sgn), uy)),
                   _mm_max_ps(_mm_xor_ps(lz, sgn), uz));
    mg = _mm_mul_ps(r, _mm_set1_ps(GR_R(3.814697265625e-6))); /* 2^-18 */
    ok = _mm_and_ps(_mm_and_ps(_mm_cmpge_ps(hx, _mm_sub_ps(lx, mg)),
                               _mm_cmple_ps(hx, _mm_add_ps(ux, mg))),
                    _mm_and_ps(_mm_cmpge_ps(hy, _mm_sub_ps(ly, mg)),
                               _mm_cmple_ps(hy, _mm_add_ps(uy, mg))));
    ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmpge_ps(hz, _mm_sub_ps(lz, mg)),
                                   _mm_cmple_ps(hz, _mm_add_ps(uz, mg))));
    m &= _mm_movemask_ps(ok);
    if (m != 0 && want_tuv) {
        _mm_storeu_ps(t4, t);
        _mm_storeu_ps(u4, _mm_mul_ps(ev, inv));
        _mm_storeu_ps(v4, _mm_mul_ps(ew, inv));
    }
    return m;
}

#endif /* GROTTO_BVH_SIMD_H */
