/*
 * bvh_trav.h - the traversal loops of bvh.c, written once and compiled
 * three times (bvh.c includes this file with TRAV_KZ 0, 1 and 2), once per
 * dominant axis kz of the ray direction. With kz a constant, the vertex
 * loads of the triangle test have fixed offsets (p[kx], p[ky], p[kz] of the
 * stored vertex floats), so the compiler schedules them freely instead of
 * indexing through the ray's permutation; the arithmetic is exactly
 * gr__tri_test's either way. Not a public header; no include guard on
 * purpose.
 *
 * Needs, from bvh.c: node, tri, bvh_ray, bvh_nodes, bvh_tris, box4,
 * rs_origin, prefetch_ref, CHILD_LEAF, TRI_LAST, STACK_SIZE; with GR_SIMD,
 * bvh_simd.h's simd_ray, simd_box4 and simd_tris instead of box4 and
 * tri_k.
 */
#if !defined(TRAV_KZ) || (TRAV_KZ != 0 && TRAV_KZ != 1 && TRAV_KZ != 2)
#error "bvh_trav.h: define TRAV_KZ as 0, 1 or 2 before including it"
#endif

#define TRAV_KX ((TRAV_KZ + 1) % 3)
#define TRAV_KY ((TRAV_KZ + 2) % 3)
#define TRAV_CAT2(a, b) a##b
#define TRAV_CAT(a, b) TRAV_CAT2(a, b)
#define TRAV_NAME(f) TRAV_CAT(f, TRAV_KZ)

/* The triangle test on a stored triangle, permuted for this kz. */
static GR__HOT_INLINE int TRAV_NAME(tri_k)(const gr__ray_setup *rs, const tri *tr, gr_real tmax,
                                           gr_real *t, gr_real *u, gr_real *v)
{
    const gr_real *p = tr->v;
    return gr__tri_test(rs, p[TRAV_KX], p[TRAV_KY], p[TRAV_KZ], p[3 + TRAV_KX], p[3 + TRAV_KY],
                        p[3 + TRAV_KZ], p[6 + TRAV_KX], p[6 + TRAV_KY], p[6 + TRAV_KZ], tmax, t, u,
                        v);
}

/* One step of the visiting order (unrolled: the loop over j kept a
 * variable shift and a counter on the traversal's critical path): slot
 * j of the node's order, when hit, becomes the next child, and the one
 * chosen before it goes on the stack (with its entry distance rt for the
 * closest hit, which also asks for its memory early: prefetch_ref). */
#ifndef TRAV_ANY_VISIT
#define TRAV_ANY_VISIT(j)                                                                          \
    do {                                                                                           \
        int c_ = (code >> (2 * (j))) & 3;                                                          \
        if ((m >> c_) & 1) {                                                                       \
            if (have) {                                                                            \
                st_ref[sp++] = ref;                                                                \
            }                                                                                      \
            ref = nd->child[c_];                                                                   \
            have = 1;                                                                              \
        }                                                                                          \
    } while (0)
#define TRAV_CLOSEST_VISIT(j)                                                                      \
    do {                                                                                           \
        int c_ = (code >> (2 * (j))) & 3;                                                          \
        if ((m >> c_) & 1) {                                                                       \
            if (have) {                                                                            \
                prefetch_ref(nodes, tris, ref);                                                    \
                st_ref[sp] = ref;                                                                  \
                st_t[sp] = rt;                                                                     \
                sp++;                                                                              \
            }                                                                                      \
            ref = nd->child[c_];                                                                   \
            rt = tn[c_];                                                                           \
            have = 1;                                                                              \
        }                                                                                          \
    } while (0)
#endif

/* Any hit, from the root reference (node 0, or CHILD_LEAF for a tree that
 * is one leaf): slot_order 1 takes the children in slot order, 0 far to
 * near (see below); a constant in each of the two callers below. */
static GR__HOT_INLINE int TRAV_NAME(anyhit_body)(const gr_bvh *bvh, const bvh_ray *br,
                                                 uint32_t ref, int slot_order)
{
    const node *nodes = bvh_nodes(bvh);
    const tri *tris = bvh_tris(bvh);
    uint32_t st_ref[STACK_SIZE];
    gr__ray_setup rs = rs_origin(br, TRAV_KX, TRAV_KY, TRAV_KZ);
    gr_real tmin = rs.tmin, tmax = rs.tmax;
    int sp = 0;
#if GR_SIMD
    simd_ray sr;
    simd_ray_init(&sr, br, &rs);
    (void)tmin;
#endif
    for (;;) {
        if ((ref & CHILD_LEAF) == 0) {
            const node *nd = &nodes[ref];
            gr_real tn[4];
#if GR_SIMD
            int m = simd_box4(&sr, nd->b, tn);
#else
            int m = box4(br, nd, tmin, tmax, tn);
#endif
            if (m != 0) {
                /* The hit children far to near by the node's order for
                 * the ray's octant (a ray that leaves the scene box before
                 * its tmax), or in slot order (a segment that ends inside
                 * it): the first in that order next, the others on
                 * the stack (the second on top). Any hit ends the query
                 * and a miss visits every hit box anyway, so the order
                 * only decides how soon a hit is found, and what it costs:
                 *  - a ray from inside an enclosure (a cave: the reflection
                 *    rays, the precompute's air segments) meets a wall
                 *    soonest in the far boxes, which hold the enclosure's
                 *    far side, while the near ones are mostly the empty
                 *    space around the origin. On the rough cave's air
                 *    segments: 1.8x the slot order, 2.4x near to far.
                 *  - a segment between two points (the water segments, the
                 *    sun's paths under water) is mostly clear, so no order
                 *    finds its rare hit much sooner, and the slot order,
                 *    which is the depth-first layout's, costs less: 1.07x
                 *    far to near on the water segments (docs/bench.md).
                 * Closest hit goes near to far: it culls by the best t.
                 * 0x1b lists slots 3, 2, 1, 0, so slot 0 comes out next. */
                int have = 0, code = slot_order ? 0x1b : nd->order[br->octant];
                TRAV_ANY_VISIT(0);
                TRAV_ANY_VISIT(1);
                TRAV_ANY_VISIT(2);
                TRAV_ANY_VISIT(3);
                continue;
            }
        } else {
            const tri *tr = tris + (ref & ~CHILD_LEAF);
#if GR_SIMD
            for (;;) {
                gr_real t4[4], u4[4], v4[4];
                int n;
                if (simd_tris(&sr, tr, TRAV_KX, TRAV_KY, TRAV_KZ, tmax, 0, &n, t4, u4, v4) != 0) {
                    return 1;
                }
                if (tr[n - 1].prim & TRI_LAST) {
                    break;
                }
                tr += n;
            }
#else
            for (;; tr++) {
                gr_real t, u, v;
                if (TRAV_NAME(tri_k)(&rs, tr, tmax, &t, &u, &v)) {
                    return 1;
                }
                if (tr->prim & TRI_LAST) {
                    break;
                }
            }
#endif
        }
        if (sp == 0) {
            return 0;
        }
        ref = st_ref[--sp];
    }
}

/* The any-hit loop compiled twice, once per visiting order, so each has
 * its own copy of the code: a segment that ends inside the scene box
 * (slot order) and a ray that leaves it (far to near). The two kinds
 * alternate in the precompute (a water segment, then its air segment),
 * and in one copy their branches shared the predictor's entries. With a
 * copy each, (b)'s alternating rays ran 1.03-1.07x faster (SIMD build,
 * rough cave; docs/bench.md). */
static int TRAV_NAME(anyhit_slot_k)(const gr_bvh *bvh, const bvh_ray *br, uint32_t ref)
{
    return TRAV_NAME(anyhit_body)(bvh, br, ref, 1);
}

static int TRAV_NAME(anyhit_far_k)(const gr_bvh *bvh, const bvh_ray *br, uint32_t ref)
{
    return TRAV_NAME(anyhit_body)(bvh, br, ref, 0);
}

static int TRAV_NAME(anyhit_k)(const gr_bvh *bvh, const bvh_ray *br, uint32_t ref)
{
    return (br->rs.tmax < br->t_exit) ? TRAV_NAME(anyhit_slot_k)(bvh, br, ref)
                                      : TRAV_NAME(anyhit_far_k)(bvh, br, ref);
}

/* Closest hit, from the root reference as above. Returns 1 and fills *hit
 * (when not NULL), or 0. */
static int TRAV_NAME(closest_k)(const gr_bvh *bvh, const bvh_ray *br, uint32_t ref, gr_hit *hit)
{
    const node *nodes = bvh_nodes(bvh);
    const tri *tris = bvh_tris(bvh);
    uint32_t st_ref[STACK_SIZE], best_p = 0;
    gr_real st_t[STACK_SIZE];
    gr__ray_setup rs = rs_origin(br, TRAV_KX, TRAV_KY, TRAV_KZ);
    gr_real tmin = rs.tmin, best_t = br->rs.tmax, best_u = GR_R(0.0), best_v = GR_R(0.0);
    int sp = 0, found = 0;
#if GR_SIMD
    simd_ray sr;
    simd_ray_init(&sr, br, &rs);
    (void)tmin;
#endif
    for (;;) {
        if ((ref & CHILD_LEAF) == 0) {
            const node *nd = &nodes[ref];
            gr_real tn[4];
#if GR_SIMD
            int m = simd_box4(&sr, nd->b, tn);
#else
            int m = box4(br, nd, tmin, best_t, tn);
#endif
            if (m != 0) {
                /* The hit children near to far by the node's order for
                 * the ray's octant: the nearest next, the others on the
                 * stack with their entry distances (farthest deepest). */
                int code = nd->order[br->octant], have = 0;
                gr_real rt = GR_R(0.0);
                TRAV_CLOSEST_VISIT(3);
                TRAV_CLOSEST_VISIT(2);
                TRAV_CLOSEST_VISIT(1);
                TRAV_CLOSEST_VISIT(0);
                continue;
            }
        } else {
            const tri *tr = tris + (ref & ~CHILD_LEAF);
#if GR_SIMD
            /* Up to 4 triangles against the best t so far, then their
             * lanes in order as the portable loop takes them: a lane it
             * would test against a best t shrunk by an earlier lane must
             * still be within it (the computed t never depends on the
             * bound, only the acceptance does). */
            for (;;) {
                gr_real t4[4], u4[4], v4[4];
                int n, l;
                int hm = simd_tris(&sr, tr, TRAV_KX, TRAV_KY, TRAV_KZ, best_t, 1, &n, t4, u4, v4);
                for (l = 0; hm != 0; l++, hm >>= 1) {
                    uint32_t p = tr[l].prim & ~TRI_LAST;
                    gr_real t = t4[l];
                    if ((hm & 1) != 0 && t <= best_t && (!found || t < best_t || p < best_p)) {
                        found = 1;
                        best_t = t;
                        best_u = u4[l];
                        best_v = v4[l];
                        best_p = p;
                    }
                }
                if (tr[n - 1].prim & TRI_LAST) {
                    break;
                }
                tr += n;
            }
            simd_ray_tmax(&sr, best_t);
#else
            for (;; tr++) {
                gr_real t, u, v;
                uint32_t p = tr->prim & ~TRI_LAST;
                if (TRAV_NAME(tri_k)(&rs, tr, best_t, &t, &u, &v)
                    && (!found || t < best_t || p < best_p)) {
                    /* The test accepted t <= best_t, so here t < best_t
                     * or a tie that the lower index wins. */
                    found = 1;
                    best_t = t;
                    best_u = u;
                    best_v = v;
                    best_p = p;
                }
                if (tr->prim & TRI_LAST) {
                    break;
                }
            }
#endif
        }
        /* Pop the next box that can still hold a hit at t <= best_t. A box
         * is culled only when it starts strictly beyond best_t, so a tie
         * with a lower index is still found. */
        for (;;) {
            if (sp == 0) {
                goto done;
            }
            sp--;
            if (!(st_t[sp] > best_t)) {
                ref = st_ref[sp];
                break;
            }
        }
    }
done:
    if (found && hit != NULL) {
        hit->t = best_t;
        hit->u = best_u;
        hit->v = best_v;
        hit->prim = best_p;
    }
    return found;
}

#undef TRAV_KX
#undef TRAV_KY
#undef TRAV_CAT2
#undef TRAV_CAT
#undef TRAV_NAME
