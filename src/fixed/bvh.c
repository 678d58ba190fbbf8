/*
 * bvh.c - the fixed-point path's binary BVH over the cave, in Q16.16.
 *
 * Build: median split of the centroids along the longest axis of their
 * bounds (an in-place quickselect, ties broken by the triangle's index,
 * so the tree is the same on every machine), leaves of up to 4 triangles.
 * Integers only, so a board may build it too.
 *
 * Rays: slabs with 1/d in Q16.16 (64-bit products), boxes rounded outward
 * and tested with a margin of 2 units, so rounding never loses a box the
 * ray passes through; triangles by Moller-Trumbore on exact 64-bit
 * products, only the two cross products rounded to Q16.16. A ray grazing
 * an edge shared by two triangles may, after that rounding, meet neither:
 * docs/fixed.md counts such pixels against the float build.
 */
#include "fx_int.h"

#define LEAF_MAX 4
#define STACK 64

static int64_t key_of(const gr_fx_tri *t, int axis)
{
    /* three times the centroid */
    return (3 * (int64_t)t->v0[axis]) + t->e1[axis] + t->e2[axis];
}

static int less(const gr_fx_tri *a, const gr_fx_tri *b, int axis)
{
    int64_t ka = key_of(a, axis), kb = key_of(b, axis);
    return (ka < kb) || (ka == kb && a->prim < b->prim);
}

static void swap(gr_fx_tri *a, gr_fx_tri *b)
{
    gr_fx_tri t = *a;
    *a = *b;
    *b = t;
}

/* Reorders t[0 .. n) so that t[k] is the k-th smallest along axis. */
static void select_k(gr_fx_tri *t, uint32_t n, uint32_t k, int axis)
{
    uint32_t lo = 0, hi = n - 1;
    while (lo < hi) {
        uint32_t i = lo, j = 0, mid = lo + ((hi - lo) / 2);
        swap(&t[mid], &t[hi]); /* pivot at hi */
        for (j = lo; j < hi; j++) {
            if (less(&t[j], &t[hi], axis)) {
                swap(&t[i], &t[j]);
                i++;
            }
        }
        swap(&t[i], &t[hi]);
        if (i == k) {
            return;
        }
        if (i < k) {
            lo = i + 1;
        } else {
            hi = i - 1;
        }
    }
}

static void grow(int32_t *lo, int32_t *hi, const int32_t *p)
{
    int k = 0;
    for (k = 0; k < 3; k++) {
        lo[k] = (p[k] < lo[k]) ? p[k] : lo[k];
        hi[k] = (p[k] > hi[k]) ? p[k] : hi[k];
    }
}

static void tri_bounds(const gr_fx_tri *t, int32_t *lo, int32_t *hi)
{
    int32_t a[3], b[3];
    int k = 0;
    for (k = 0; k < 3; k++) {
        a[k] = t->v0[k] + t->e1[k];
        b[k] = t->v0[k] + t->e2[k];
    }
    grow(lo, hi, t->v0);
    grow(lo, hi, a);
    grow(lo, hi, b);
}

uint32_t gr__fx_bvh_build(gr_fx_tri *tris, uint32_t n, gr_fx_node *nodes, uint32_t *perm)
{
    /* a stack of (node, first, count) still to split */
    uint32_t st[3 * STACK], sp = 0, used = 1;
    (void)perm;
    if (n == 0) {
        return 0;
    }
    st[0] = 0;
    st[1] = 0;
    st[2] = n;
    sp = 1;
    while (sp > 0) {
        uint32_t id = st[3 * (sp - 1)], first = st[(3 * (sp - 1)) + 1], cnt = st[(3 * (sp - 1)) + 2];
        gr_fx_node *nd = &nodes[id];
        int64_t clo[3], chi[3];
        uint32_t i = 0;
        int k = 0, axis = 0;
        sp--;
        for (k = 0; k < 3; k++) {
            nd->lo[k] = 0x7fffffff;
            nd->hi[k] = -0x7fffffff;
            clo[k] = INT64_MAX;
            chi[k] = INT64_MIN;
        }
        for (i = first; i < first + cnt; i++) {
            tri_bounds(&tris[i], nd->lo, nd->hi);
            for (k = 0; k < 3; k++) {
                int64_t c = key_of(&tris[i], k);
                clo[k] = (c < clo[k]) ? c : clo[k];
                chi[k] = (c > chi[k]) ? c : chi[k];
            }
        }
        for (k = 0; k < 3; k++) {
            nd->lo[k] -= 1;
            nd->hi[k] += 1;
        }
        if (cnt <= LEAF_MAX || sp + 2 > STACK) {
            nd->first = first;
            nd->count = cnt;
            continue;
        }
        for (k = 1; k < 3; k++) {
            if (chi[k] - clo[k] > chi[axis] - clo[axis]) {
                axis = k;
            }
        }
        select_k(&tris[first], cnt, cnt / 2, axis);
        nd->first = used;
        nd->count = 0;
        used += 2;
        st[3 * sp] = nd->first;
        st[(3 * sp) + 1] = first;
        st[(3 * sp) + 2] = cnt / 2;
        sp++;
        st[3 * sp] = nd->first + 1;
        st[(3 * sp) + 1] = first + (cnt / 2);
        st[(3 * sp) + 2] = cnt - (cnt / 2);
        sp++;
    }
    return used;
}

void gr__fx_ray(fx_ray *r, const int32_t *o, const int32_t *d, int32_t tmax)
{
    int k = 0;
    for (k = 0; k < 3; k++) {
        r->o[k] = o[k];
        r->d[k] = d[k];
        /* 1/d in Q16.16: 2^32 / d, at most 2^30 in magnitude so that the
         * slab products fit; 0 marks |d| < 4 units (6e-5), a ray nearly
         * parallel to the slab, tested against the slab widened by how
         * far it moves across it */
        r->inv[k] = (d[k] > -4 && d[k] < 4) ? 0 : (((int64_t)1 << 32) / d[k]);
    }
    r->tmax = tmax;
}

/* The ray's parameter range in node nd, or 0 if it misses; *tn its entry. */
static int box(const gr_fx_node *nd, const fx_ray *r, int64_t tmax, int64_t *tn)
{
    int64_t t0 = 0, t1 = tmax;
    int k = 0;
    for (k = 0; k < 3; k++) {
        int64_t a = (int64_t)nd->lo[k] - r->o[k], b = (int64_t)nd->hi[k] - r->o[k];
        if (r->inv[k] == 0) {
            int64_t m = fx_sar((int64_t)(r->d[k] < 0 ? -r->d[k] : r->d[k]) * tmax, 16) + 2;
            if (a > m || b < -m) {
                return 0;
            }
            continue;
        }
        {
            int64_t ta = fx_sar(a * r->inv[k], 16), tb = fx_sar(b * r->inv[k], 16);
            if (ta > tb) {
                int64_t s = ta;
                ta = tb;
                tb = s;
            }
            t0 = (ta - 2 > t0) ? ta - 2 : t0;
            t1 = (tb + 2 < t1) ? tb + 2 : t1;
        }
    }
    *tn = t0;
    return t0 <= t1;
}

/* Ray against triangle: 1 with t in (0, tmax) and the barycentrics. */
int gr__fx_tri_hit(const gr_fx_tri *tr, const fx_ray *r, int32_t tmax, fx_hit *h)
{
    const int32_t *d = r->d, *e1 = tr->e1, *e2 = tr->e2;
    int64_t p[3], q[3], tv[3], det = 0, u = 0, v = 0, t = 0;
    int k = 0;
    p[0] = fx_rsh(((int64_t)d[1] * e2[2]) - ((int64_t)d[2] * e2[1]), 16);
    p[1] = fx_rsh(((int64_t)d[2] * e2[0]) - ((int64_t)d[0] * e2[2]), 16);
    p[2] = fx_rsh(((int64_t)d[0] * e2[1]) - ((int64_t)d[1] * e2[0]), 16);
    det = (e1[0] * p[0]) + (e1[1] * p[1]) + (e1[2] * p[2]);
    if (det == 0) {
        return 0;
    }
    for (k = 0; k < 3; k++) {
        tv[k] = (int64_t)r->o[k] - tr->v0[k];
    }
    u = (tv[0] * p[0]) + (tv[1] * p[1]) + (tv[2] * p[2]);
    q[0] = fx_rsh((tv[1] * e1[2]) - (tv[2] * e1[1]), 16);
    q[1] = fx_rsh((tv[2] * e1[0]) - (tv[0] * e1[2]), 16);
    q[2] = fx_rsh((tv[0] * e1[1]) - (tv[1] * e1[0]), 16);
    v = (d[0] * q[0]) + (d[1] * q[1]) + (d[2] * q[2]);
    t = (e2[0] * q[0]) + (e2[1] * q[1]) + (e2[2] * q[2]);
    if (det < 0) {
        det = -det;
        u = -u;
        v = -v;
        t = -t;
    }
    if (u < 0 || v < 0 || u + v > det || t <= 0) {
        return 0;
    }
    {
        int32_t tq = gr__fx_div(t, det);
        if (tq <= 0 || tq >= tmax) {
            return 0;
        }
        h->t = tq;
        h->u = gr__fx_div(u, det);
        h->v = gr__fx_div(v, det);
        h->prim = tr->prim;
    }
    return 1;
}

static int walk(const gr_fx_bvh *b, const fx_ray *r, fx_hit *h, int any)
{
    uint32_t st[STACK];
    int sp = 0, found = 0;
    int32_t tmax = r->tmax;
    int64_t tn = 0;
    if (b->n_nodes == 0 || !box(&b->nodes[0], r, tmax, &tn)) {
        return 0;
    }
    st[sp++] = 0;
    while (sp > 0) {
        const gr_fx_node *nd = &b->nodes[st[--sp]];
        if (!box(nd, r, tmax, &tn)) {
            continue;
        }
        if (nd->count > 0) {
            uint32_t i = 0;
            for (i = nd->first; i < nd->first + nd->count; i++) {
                fx_hit c;
                if (gr__fx_tri_hit(&b->tris[i], r, tmax, &c)) {
                    /* equal t: the lower triangle index, as the order of
                     * the walk must not matter */
                    if (!found || c.t < h->t || (c.t == h->t && c.prim < h->prim)) {
                        *h = c;
                    }
                    found = 1;
                    if (any) {
                        return 1;
                    }
                    tmax = h->t + 1;
                }
            }
            continue;
        }
        {
            int64_t ta = 0, tb = 0;
            int ha = box(&b->nodes[nd->first], r, tmax, &ta);
            int hb = box(&b->nodes[nd->first + 1], r, tmax, &tb);
            if (ha && hb && sp + 2 <= STACK) {
                /* the nearer child on top */
                st[sp++] = (ta <= tb) ? nd->first + 1 : nd->first;
                st[sp++] = (ta <= tb) ? nd->first : nd->first + 1;
            } else if (ha && sp < STACK) {
                st[sp++] = nd->first;
            } else if (hb && sp < STACK) {
                st[sp++] = nd->first + 1;
            }
        }
    }
    return found;
}

int gr__fx_closest(const gr_fx_bvh *b, const fx_ray *r, fx_hit *h)
{
    return walk(b, r, h, 0);
}

int gr__fx_occluded(const gr_fx_bvh *b, const fx_ray *r)
{
    fx_hit h;
    return walk(b, r, &h, 1);
}
