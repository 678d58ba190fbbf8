/*
 * test_bvh.c - the BVH against its oracle, the exhaustive loops.
 *
 * The BVH and gr_mesh_intersect / gr_mesh_occluded share one ray/triangle
 * test (src/geom/geom_int.h), so they must agree exactly: the same hit or
 * miss for any hit, and the same triangle and the same bits of t, u, v for
 * the closest hit. Checked on random triangle soups of many sizes (with
 * degenerate, coplanar and duplicated triangles, so ties in t happen) and
 * on the built-in cave, over several hundred thousand rays of every kind:
 * random, from the camera, from inside, from points on the surface with
 * tmin 0, axis-aligned (zero direction components), with short tmax,
 * with NaN, infinite and zero directions. Also: the batch queries equal
 * the single ones; watertightness through the tree (rays aimed exactly at
 * the vertices and edges of an icosphere); a tree that takes the
 * collapse's fallback path; the build is deterministic
 * (same bytes twice, and a pinned checksum of the cave's tree, the same
 * with gcc, clang and on aarch64); sizes, config validation, errors,
 * statistics. Random numbers come from gr_hash64 via gr_test_rnd.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grotto/geom.h"
#include "grotto/raster.h"
#include "gr_test.h"

/* Pinned: the FNV-1a 64 hash of the built-in cave's tree bytes with the
 * default config. Changes only with the build algorithm, the tree layout
 * or the cave (re-pinned for the 128-byte nodes with their octant orders
 * and the default max_leaf_tris of 6; the same with gcc and clang on
 * x86-64 and with gcc on aarch64 under qemu). */
#define CAVE_TREE_CHECKSUM 0x595de969892f8b71ULL

/* ---- helpers --------------------------------------------------------------- */

/* A BVH in malloc'ed memory (aligned by hand to 16 bytes). */
typedef struct tbvh {
    void *raw, *scratch;
    gr_bvh *bvh;
    size_t tree_bytes, scratch_bytes;
} tbvh;

static void *align16(void *p) { return (void *)(((uintptr_t)p + 15u) & ~(uintptr_t)15u); }

static void tbvh_build(tbvh *tb, const gr_mesh *m, const gr_bvh_config *cfg)
{
    gr_error err;
    assert_int_equal(gr_bvh_build_size(m->n_tris, cfg, &tb->tree_bytes, &tb->scratch_bytes, &err),
                     GR_OK);
    tb->raw = malloc(tb->tree_bytes + 16u);
    tb->scratch = malloc(tb->scratch_bytes + 8u);
    assert_non_null(tb->raw);
    assert_non_null(tb->scratch);
    /* Garbage in the memory must not reach the tree's bytes. */
    memset(tb->raw, 0xa5, tb->tree_bytes + 16u);
    memset(tb->scratch, 0x5a, tb->scratch_bytes + 8u);
    tb->bvh = NULL;
    if (gr_bvh_build(m, cfg, align16(tb->raw), tb->tree_bytes, tb->scratch, tb->scratch_bytes,
                     &tb->bvh, &err)
        != GR_OK) {
        fail_msg("bvh build failed: %s", err.msg);
    }
    assert_ptr_equal(tb->bvh, align16(tb->raw));
}

static void tbvh_free(tbvh *tb)
{
    free(tb->raw);
    free(tb->scratch);
    tb->raw = tb->scratch = NULL;
    tb->bvh = NULL;
}

static uint64_t fnv1a(const void *p, size_t n)
{
    const unsigned char *b = p;
    uint64_t h = 0xcbf29ce484222325ULL;
    size_t i;
    for (i = 0; i < n; i++) {
        h ^= b[i];
        h *= 0x100000001b3ULL;
    }
    return h;
}

static long n_checked;

/* The BVH and the exhaustive loops agree on r, bit for bit. */
static void check_ray(const gr_mesh *m, const gr_bvh *bvh, const gr_ray *r)
{
    gr_hit a, b;
    int ha, hb, oa, ob;
    memset(&a, 0, sizeof a);
    memset(&b, 0, sizeof b);
    ha = gr_bvh_intersect(bvh, r, &a);
    hb = gr_mesh_intersect(m, r, &b);
    oa = gr_bvh_occluded(bvh, r);
    ob = gr_mesh_occluded(m, r);
    n_checked++;
    if (ha != hb || oa != ob) {
        fail_msg("ray %ld o=(%a %a %a) d=(%a %a %a) [%a %a]: bvh hit %d occl %d, mesh hit %d occl %d",
                 n_checked, (double)r->org.x, (double)r->org.y, (double)r->org.z, (double)r->dir.x,
                 (double)r->dir.y, (double)r->dir.z, (double)r->tmin, (double)r->tmax, ha, oa, hb,
                 ob);
    }
    assert_int_equal(ha, oa); /* a closest hit exists iff some hit does */
    if (ha) {
        if (a.prim != b.prim || memcmp(&a.t, &b.t, sizeof a.t) != 0
            || memcmp(&a.u, &b.u, sizeof a.u) != 0 || memcmp(&a.v, &b.v, sizeof a.v) != 0) {
            fail_msg("ray %ld: bvh prim %u t %a u %a v %a, mesh prim %u t %a u %a v %a", n_checked,
                     (unsigned)a.prim, (double)a.t, (double)a.u, (double)a.v, (unsigned)b.prim,
                     (double)b.t, (double)b.u, (double)b.v);
        }
    }
}

static gr_vec3 rnd_in(gr_vec3 lo, gr_vec3 hi)
{
    return gr_v3(lo.x + ((hi.x - lo.x) * gr_test_rnd()), lo.y + ((hi.y - lo.y) * gr_test_rnd()),
                 lo.z + ((hi.z - lo.z) * gr_test_rnd()));
}

static gr_vec3 rnd_dir(void)
{
    for (;;) {
        gr_vec3 d = gr_v3(gr_test_rnds(), gr_test_rnds(), gr_test_rnds());
        float l2 = gr_v3_dot(d, d);
        if (l2 > 1e-4f && l2 <= 1.0f) {
            return d; /* not normalised: t in units of |d| */
        }
    }
}

/* A random point on triangle i of m. */
static gr_vec3 rnd_on_tri(const gr_mesh *m, uint32_t i)
{
    gr_vec3 a = m->verts[m->idx[3 * i]], b = m->verts[m->idx[3 * i + 1]],
            c = m->verts[m->idx[3 * i + 2]];
    float u = gr_test_rnd(), v = gr_test_rnd();
    if (u + v > 1.0f) {
        u = 1.0f - u;
        v = 1.0f - v;
    }
    return gr_v3_add(a, gr_v3_add(gr_v3_scale(gr_v3_sub(b, a), u), gr_v3_scale(gr_v3_sub(c, a), v)));
}

static void mesh_box(const gr_mesh *m, gr_vec3 *lo, gr_vec3 *hi)
{
    uint32_t i;
    *lo = gr_v3(1e30f, 1e30f, 1e30f);
    *hi = gr_v3(-1e30f, -1e30f, -1e30f);
    for (i = 0; i < m->n_verts; i++) {
        gr_vec3 p = m->verts[i];
        lo->x = fminf(lo->x, p.x); lo->y = fminf(lo->y, p.y); lo->z = fminf(lo->z, p.z);
        hi->x = fmaxf(hi->x, p.x); hi->y = fmaxf(hi->y, p.y); hi->z = fmaxf(hi->z, p.z);
    }
    if (m->n_verts == 0) {
        *lo = gr_v3(-1.0f, -1.0f, -1.0f);
        *hi = gr_v3(1.0f, 1.0f, 1.0f);
    }
}

/* n_rays rays of every kind against m and its BVH. */
static void check_rays(const gr_mesh *m, const gr_bvh *bvh, int n_rays)
{
    gr_vec3 lo, hi, pad, glo, ghi;
    int i;
    mesh_box(m, &lo, &hi);
    pad = gr_v3_scale(gr_v3_sub(hi, lo), 0.25f);
    glo = gr_v3_sub(lo, pad);
    ghi = gr_v3_add(hi, pad);
    for (i = 0; i < n_rays; i++) {
        int kind = i % 10;
        gr_ray r = gr_test_ray(rnd_in(glo, ghi), rnd_dir(), 0.0f, INFINITY);
        if (kind == 1 && m->n_tris > 0) {
            /* From a point on a surface, tmin 0: the start triangle (or a
             * neighbour) may be hit at t ~ 0; both must agree. */
            r.org = rnd_on_tri(m, (uint32_t)(gr_test_rnd() * (float)m->n_tris) % m->n_tris);
        } else if (kind == 2) {
            /* Axis-aligned: one or two zero components. */
            int z = (int)(gr_test_rnd() * 3.0f) % 3;
            if (z == 0) {
                r.dir.x = 0.0f;
            } else if (z == 1) {
                r.dir.y = 0.0f;
            } else {
                r.dir.z = 0.0f;
            }
            if (gr_test_rnd() < 0.5f) {
                r.dir.x = (z == 0) ? -0.0f : 0.0f;
                r.dir.y = (z == 1) ? r.dir.y : 0.0f;
                if (r.dir.x == 0.0f && r.dir.y == 0.0f && r.dir.z == 0.0f) {
                    r.dir.z = 1.0f;
                }
            }
        } else if (kind == 3) {
            /* A short segment. */
            r.tmin = gr_test_rnd() * 0.5f;
            r.tmax = r.tmin + (gr_test_rnd() * 2.0f);
        } else if (kind == 4 && m->n_tris > 0) {
            /* Aimed at a triangle's vertex or edge, from far away. */
            uint32_t t = (uint32_t)(gr_test_rnd() * (float)m->n_tris) % m->n_tris;
            gr_vec3 a = m->verts[m->idx[3 * t]], b = m->verts[m->idx[3 * t + 1]];
            gr_vec3 p = (i % 20 < 10) ? a : gr_v3_madd(a, gr_v3_sub(b, a), gr_test_rnd());
            r.dir = gr_v3_sub(p, r.org);
            if (r.dir.x == 0.0f && r.dir.y == 0.0f && r.dir.z == 0.0f) {
                r.dir.x = 1.0f;
            }
        } else if (kind == 5) {
            /* tmax exactly at a hit: the inclusive bound and ties. */
            gr_hit h;
            if (gr_mesh_intersect(m, &r, &h)) {
                r.tmax = h.t;
                if (i % 20 < 10) {
                    r.tmin = h.t;
                }
            }
        } else if (kind == 6) {
            /* Negative tmin: hits behind the origin count. */
            r.tmin = -1e3f;
        } else if (kind == 7) {
            /* A tiny direction (t values huge) or a huge one. */
            r.dir = gr_v3_scale(r.dir, (i % 20 < 10) ? 1e-20f : 1e20f);
        } else if (kind == 8 && i % 40 < 20) {
            /* A subnormal component, of either sign: its inverse
             * overflows, so the BVH takes its brute-force path. */
            float tiny = (i % 80 < 40) ? 1e-40f : -1e-40f;
            int z = (int)(gr_test_rnd() * 3.0f) % 3;
            if (z == 0) {
                r.dir.x = tiny;
            } else if (z == 1) {
                r.dir.y = tiny;
            } else {
                r.dir.z = tiny;
            }
        }
        check_ray(m, bvh, &r);
    }
    /* Bad rays: NaN, infinite and zero directions, a NaN origin, NaN and
     * empty segments. */
    {
        static const float bad[][3] = {{0.0f, 0.0f, 0.0f}, {-0.0f, 0.0f, -0.0f}};
        gr_ray r = gr_test_ray(gr_v3(0.0f, 0.0f, 0.0f), gr_v3(0.0f, 0.0f, 0.0f), 0.0f, INFINITY);
        gr_hit h;
        size_t k;
        for (k = 0; k < sizeof bad / sizeof bad[0]; k++) {
            r.dir = gr_v3(bad[k][0], bad[k][1], bad[k][2]);
            assert_int_equal(gr_bvh_intersect(bvh, &r, &h), 0);
            assert_int_equal(gr_bvh_occluded(bvh, &r), 0);
        }
        r.dir = gr_v3(NAN, 1.0f, 0.0f);
        check_ray(m, bvh, &r);
        assert_int_equal(gr_bvh_occluded(bvh, &r), 0);
        r.dir = gr_v3(0.0f, INFINITY, 0.0f);
        check_ray(m, bvh, &r);
        assert_int_equal(gr_bvh_occluded(bvh, &r), 0);
        r.dir = gr_v3(0.0f, 1.0f, 0.0f);
        r.org = gr_v3(NAN, 0.0f, 0.0f);
        check_ray(m, bvh, &r);
        assert_int_equal(gr_bvh_occluded(bvh, &r), 0);
        r.org = gr_v3(0.0f, 0.0f, 0.0f);
        r.tmax = NAN;
        check_ray(m, bvh, &r);
        r.tmax = 1.0f;
        r.tmin = NAN;
        check_ray(m, bvh, &r);
        r.tmin = 2.0f;
        check_ray(m, bvh, &r);
        assert_int_equal(gr_bvh_intersect(NULL, &r, &h), 0);
        assert_int_equal(gr_bvh_intersect(bvh, NULL, &h), 0);
        assert_int_equal(gr_bvh_occluded(NULL, &r), 0);
        assert_int_equal(gr_bvh_occluded(bvh, NULL), 0);
    }
}

/* A random soup: n triangles in [-1, 1]^3 of mixed sizes, with degenerate
 * ones (a repeated vertex, three collinear points), a coplanar sheet
 * (z = 0.25 exactly), and duplicates (the same vertices, in the same and
 * in reversed order, so ties in t are common). Arrays hold 3 n. */
static gr_mesh make_soup(uint32_t n, gr_vec3 *v, uint32_t *idx)
{
    gr_mesh m;
    uint32_t i, nv = 0;
    for (i = 0; i < n; i++) {
        int kind = (int)(gr_hash64(i * 7u + n) % 10u);
        gr_vec3 c = gr_v3(gr_test_rnds(), gr_test_rnds(), gr_test_rnds());
        float s = (gr_test_rnd() < 0.9f) ? 0.1f : 1.0f;
        if (kind == 0 && i > 0) {
            /* A duplicate of an earlier triangle. */
            uint32_t j = (uint32_t)(gr_test_rnd() * (float)i) % i;
            int rev = gr_test_rnd() < 0.5f;
            idx[3 * i] = idx[3 * j];
            idx[3 * i + 1] = idx[3 * j + (rev ? 2 : 1)];
            idx[3 * i + 2] = idx[3 * j + (rev ? 1 : 2)];
            continue;
        }
        v[nv] = gr_v3_add(c, gr_v3(gr_test_rnds() * s, gr_test_rnds() * s, gr_test_rnds() * s));
        v[nv + 1] = gr_v3_add(c, gr_v3(gr_test_rnds() * s, gr_test_rnds() * s, gr_test_rnds() * s));
        if (kind == 1) {
            v[nv + 2] = v[nv]; /* a repeated vertex */
        } else if (kind == 2) {
            v[nv + 2] = gr_v3_scale(gr_v3_add(v[nv], v[nv + 1]), 0.5f); /* collinear-ish */
        } else {
            v[nv + 2] = gr_v3_add(c, gr_v3(gr_test_rnds() * s, gr_test_rnds() * s, gr_test_rnds() * s));
        }
        if (kind == 3) {
            v[nv].z = v[nv + 1].z = v[nv + 2].z = 0.25f; /* coplanar sheet */
        }
        idx[3 * i] = nv;
        idx[3 * i + 1] = nv + 1;
        idx[3 * i + 2] = nv + 2;
        nv += 3;
    }
    m.verts = v;
    m.idx = idx;
    m.n_verts = nv;
    m.n_tris = n;
    return m;
}

typedef struct cave_fix {
    gr_vec3 *v;
    uint32_t *idx;
    gr_mesh m;
} cave_fix;

static void cave_make(cave_fix *c)
{
    uint32_t nv, nt;
    gr_cave_builtin_counts(&nv, &nt);
    c->v = calloc(nv, sizeof *c->v);
    c->idx = calloc(3 * (size_t)nt, sizeof *c->idx);
    assert_non_null(c->v);
    assert_non_null(c->idx);
    gr_cave_builtin_build(c->v, c->idx, &c->m);
}

static void cave_free(cave_fix *c)
{
    free(c->v);
    free(c->idx);
}

/* ---- tests ------------------------------------------------------------------ */

static void test_soups(void **state)
{
    static const uint32_t sizes[] = {0, 1, 2, 3, 5, 7, 17, 64, 300, 2000, 6000};
    size_t s;
    gr_vec3 *v = malloc(3 * 6000 * sizeof *v);
    uint32_t *idx = malloc(3 * 6000 * sizeof *idx);
    (void)state;
    assert_non_null(v);
    assert_non_null(idx);
    gr_test_seed(11u);
    for (s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
        gr_mesh m = make_soup(sizes[s], v, idx);
        tbvh tb;
        int n_rays = (sizes[s] >= 2000) ? 8000 : 3000;
        tbvh_build(&tb, &m, NULL);
        check_rays(&m, tb.bvh, n_rays);
        tbvh_free(&tb);
    }
    free(v);
    free(idx);
}

static void test_configs(void **state)
{
    static const int cfgs[][2] = {{4, 1}, {4, 16}, {64, 1}, {64, 16}, {7, 3}, {16, 2}, {32, 8}};
    size_t k;
    gr_vec3 *v = malloc(3 * 1500 * sizeof *v);
    uint32_t *idx = malloc(3 * 1500 * sizeof *idx);
    (void)state;
    gr_test_seed(12u);
    for (k = 0; k < sizeof cfgs / sizeof cfgs[0]; k++) {
        gr_mesh m = make_soup(1500, v, idx);
        gr_bvh_config c;
        gr_bvh_stats st;
        tbvh tb;
        c.bins = cfgs[k][0];
        c.max_leaf_tris = cfgs[k][1];
        tbvh_build(&tb, &m, &c);
        gr_bvh_get_stats(tb.bvh, &st);
        assert_int_equal(st.n_tris, 1500u);
        assert_int_equal(st.n_nodes, 2u * st.n_leaves - 1u);
        assert_true(st.max_depth < 64u);
        check_rays(&m, tb.bvh, 3000);
        tbvh_free(&tb);
    }
    free(v);
    free(idx);
}

/* Every triangle of one tiny spot: equal centroids force the median
 * fallback, and identical triangles make every hit a tie. */
static void test_degenerate_centroids(void **state)
{
    enum { N = 700 };
    gr_vec3 *v = malloc(3 * N * sizeof *v);
    uint32_t *idx = malloc(3 * N * sizeof *idx);
    uint32_t i;
    gr_mesh m;
    tbvh tb;
    gr_bvh_stats st;
    gr_hit h;
    gr_ray r;
    (void)state;
    for (i = 0; i < N; i++) {
        /* Symmetric about the same centroid, different shapes. */
        float s = 0.5f + (0.001f * (float)(i % 50u));
        v[3 * i] = gr_v3(-s, -s, 0.0f);
        v[3 * i + 1] = gr_v3(s, -s, 0.0f);
        v[3 * i + 2] = (i % 2u == 0u) ? gr_v3(-s, s, 0.0f) : gr_v3(s, s, 0.0f);
        if (i >= N / 2) {
            v[3 * i] = gr_v3(-1.0f, -1.0f, 0.0f); /* exact duplicates */
            v[3 * i + 1] = gr_v3(1.0f, -1.0f, 0.0f);
            v[3 * i + 2] = gr_v3(-1.0f, 1.0f, 0.0f);
        }
        idx[3 * i] = 3 * i;
        idx[3 * i + 1] = 3 * i + 1;
        idx[3 * i + 2] = 3 * i + 2;
    }
    m.verts = v;
    m.idx = idx;
    m.n_verts = 3 * N;
    m.n_tris = N;
    tbvh_build(&tb, &m, NULL);
    gr_bvh_get_stats(tb.bvh, &st);
    assert_true(st.max_depth < 64u);
    gr_test_seed(13u);
    check_rays(&m, tb.bvh, 3000);
    /* Straight down onto the stack: all 700 are hit at t ~ 1 (rounded
     * differently per shape); the oracle's choice among them. */
    r = gr_test_ray(gr_v3(-0.2f, -0.2f, 1.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, INFINITY);
    check_ray(&m, tb.bvh, &r);
    assert_int_equal(gr_bvh_intersect(tb.bvh, &r, &h), 1);
    assert_true(fabsf(h.t - 1.0f) < 1e-6f);
    tbvh_free(&tb);
    free(v);
    free(idx);
}

/* A direction whose components are so small that 1 / d overflows on an
 * axis (below 2^-128) while the hit is still at a finite t: from x = -1.1,
 * outside the x range of every box, the ray reaches the triangles at
 * x = -0.93 only at t ~ 1.7e38. The slab test with an infinite inverse
 * would call that a miss; the BVH must see it (its brute-force path) as
 * the oracle does. A 4 x 4 strip of squares at y = 1, so the tree has
 * inner nodes. */
static void test_tiny_direction(void **state)
{
    gr_vec3 v[4 * 4 * 4];
    uint32_t idx[4 * 4 * 6];
    gr_vec3 orgs[3];
    gr_real tmax[3];
    uint8_t out[3];
    uint32_t i, j, nv = 0, nt = 0;
    gr_mesh m;
    tbvh tb;
    gr_ray r;
    (void)state;
    for (j = 0; j < 4; j++) {
        for (i = 0; i < 4; i++) {
            float x0 = -1.0f + (0.5f * (float)i), z0 = -1.0f + (0.5f * (float)j);
            v[nv] = gr_v3(x0, 1.0f, z0);
            v[nv + 1] = gr_v3(x0 + 0.5f, 1.0f, z0);
            v[nv + 2] = gr_v3(x0 + 0.5f, 1.0f, z0 + 0.5f);
            v[nv + 3] = gr_v3(x0, 1.0f, z0 + 0.5f);
            idx[3 * nt] = nv;
            idx[3 * nt + 1] = nv + 1;
            idx[3 * nt + 2] = nv + 2;
            idx[3 * nt + 3] = nv;
            idx[3 * nt + 4] = nv + 2;
            idx[3 * nt + 5] = nv + 3;
            nv += 4;
            nt += 2;
        }
    }
    m.verts = v;
    m.idx = idx;
    m.n_verts = nv;
    m.n_tris = nt;
    tbvh_build(&tb, &m, NULL);
    r = gr_test_ray(gr_v3(-1.1f, 0.5f, 0.05f), gr_v3(1e-39f, 3e-39f, 0.0f), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_occluded(&m, &r), 1); /* the case is real */
    check_ray(&m, tb.bvh, &r);
    r.dir.x = -1e-39f; /* away from the squares: a miss */
    assert_int_equal(gr_mesh_occluded(&m, &r), 0);
    check_ray(&m, tb.bvh, &r);
    /* The batch by direction takes the same path. */
    orgs[0] = gr_v3(-1.1f, 0.5f, 0.05f);
    orgs[1] = gr_v3(-1.1f, 0.5f, 2.0f);
    orgs[2] = gr_v3(-1.01f, 0.2f, -0.3f);
    for (i = 0; i < 3; i++) {
        tmax[i] = INFINITY;
    }
    gr_bvh_occluded_dir(tb.bvh, gr_v3(1e-39f, 3e-39f, 0.0f), orgs, 0.0f, tmax, 3, out);
    for (i = 0; i < 3; i++) {
        r = gr_test_ray(orgs[i], gr_v3(1e-39f, 3e-39f, 0.0f), 0.0f, INFINITY);
        assert_int_equal(out[i], gr_mesh_occluded(&m, &r));
    }
    assert_int_equal(out[0], 1);
    assert_int_equal(out[1], 0);
    tbvh_free(&tb);
}

/* Eight clusters of three small triangles at the corners of a cube, with
 * max_leaf_tris = 4 (K = 3): the
 * binary tree is complete, 8 leaves of exactly K = 3 triangles, the most
 * leaves the size bound allows. Collapsing it top down (the biggest boxes
 * first) would need 5 four-wide nodes where 24 triangles reserve 4, so
 * this exercises the build's bottom-up fallback; the queries must still
 * agree with the oracle. */
static void test_collapse_fallback(void **state)
{
    gr_vec3 v[72];
    uint32_t idx[72], i;
    gr_mesh m;
    tbvh tb;
    gr_bvh_stats st;
    gr_bvh_config cfg;
    (void)state;
    for (i = 0; i < 24; i++) {
        uint32_t c = i / 3u, k = i % 3u;
        gr_vec3 o = gr_v3((c & 1u) ? 10.0f : -10.0f, (c & 2u) ? 10.0f : -10.0f,
                          (c & 4u) ? 10.0f : -10.0f);
        o = gr_v3_add(o, gr_v3(0.3f * (float)k, 0.1f * (float)k, 0.0f));
        v[3 * i] = o;
        v[3 * i + 1] = gr_v3_add(o, gr_v3(0.2f, 0.0f, 0.05f));
        v[3 * i + 2] = gr_v3_add(o, gr_v3(0.0f, 0.2f, 0.1f));
        idx[3 * i] = 3 * i;
        idx[3 * i + 1] = 3 * i + 1;
        idx[3 * i + 2] = 3 * i + 2;
    }
    m.verts = v;
    m.idx = idx;
    m.n_verts = 72;
    m.n_tris = 24;
    cfg = gr_bvh_config_default();
    cfg.max_leaf_tris = 4;
    tbvh_build(&tb, &m, &cfg);
    gr_bvh_get_stats(tb.bvh, &st);
    assert_int_equal(st.n_leaves, 8u);
    assert_int_equal(st.n_nodes, 15u);
    gr_test_seed(18u);
    check_rays(&m, tb.bvh, 20000);
    /* Straight at every triangle's centroid, from outside the cube. */
    for (i = 0; i < 24; i++) {
        gr_vec3 c = gr_v3_scale(gr_v3_add(v[3 * i], gr_v3_add(v[3 * i + 1], v[3 * i + 2])),
                                1.0f / 3.0f);
        gr_ray r = gr_test_ray(gr_v3_scale(c, 3.0f), gr_v3_scale(c, -1.0f), 0.0f, INFINITY);
        check_ray(&m, tb.bvh, &r);
        assert_int_equal(gr_bvh_occluded(tb.bvh, &r), 1);
    }
    tbvh_free(&tb);
}

static void test_cave(void **state)
{
    cave_fix c;
    tbvh tb;
    gr_camera cam;
    gr_camera_desc cd;
    gr_error err;
    gr_vec3 lo, hi;
    int i, j;
    (void)state;
    cave_make(&c);
    tbvh_build(&tb, &c.m, NULL);
    gr_test_seed(14u);
    /* Every kind of ray, from around and inside the cave. */
    check_rays(&c.m, tb.bvh, 40000);
    /* The default view: every 4th pixel of 640 x 480. */
    cd.position = gr_v3(5.0f, 1.2f, -24.0f);
    cd.look_at = gr_v3(0.0f, 2.5f, 0.0f);
    cd.up = gr_v3(0.0f, 1.0f, 0.0f);
    cd.vfov = 65.0f;
    assert_int_equal(gr_camera_init(&cam, &cd, 640, 480, &err), GR_OK);
    for (j = 0; j < 480; j += 4) {
        for (i = 0; i < 640; i += 4) {
            gr_ray r = gr_camera_ray(&cam, (float)i + 0.5f, (float)j + 0.5f);
            check_ray(&c.m, tb.bvh, &r);
        }
    }
    /* From inside the chamber in every direction, and from points on the
     * rock with tmin 0 (a shading point's shadow and reflection rays). */
    mesh_box(&c.m, &lo, &hi);
    for (i = 0; i < 30000; i++) {
        gr_ray r;
        if (i % 2 == 0) {
            r = gr_test_ray(rnd_in(gr_v3(-4.0f, -3.0f, 3.0f), gr_v3(4.0f, 4.0f, 14.0f)),
                            gr_v3_normalize(rnd_dir()), 0.0f, INFINITY);
        } else {
            uint32_t t = (uint32_t)(gr_test_rnd() * (float)c.m.n_tris) % c.m.n_tris;
            r = gr_test_ray(rnd_on_tri(&c.m, t), gr_v3_normalize(rnd_dir()), 0.0f,
                            (i % 4 == 1) ? INFINITY : 5.0f * gr_test_rnd());
        }
        check_ray(&c.m, tb.bvh, &r);
    }
    tbvh_free(&tb);
    cave_free(&c);
}

static void test_batch(void **state)
{
    enum { N = 2000 };
    cave_fix c;
    tbvh tb;
    gr_vec3 *orgs = malloc(N * sizeof *orgs), *dirs = malloc(N * sizeof *dirs);
    float *tmax = malloc(N * sizeof *tmax);
    uint8_t *out = malloc(N);
    int k, i;
    (void)state;
    cave_make(&c);
    tbvh_build(&tb, &c.m, NULL);
    gr_test_seed(15u);
    for (k = 0; k < 12; k++) {
        gr_vec3 d = gr_v3_normalize(rnd_dir()), o;
        float tmin = (k % 3 == 0) ? 0.0f : 0.01f;
        if (k == 10) {
            d = gr_v3(0.0f, 1.0f, 0.0f); /* zero components */
        } else if (k == 11) {
            d = gr_v3(0.0f, 0.0f, 0.0f); /* hits nothing */
        }
        for (i = 0; i < N; i++) {
            uint32_t t = (uint32_t)(gr_test_rnd() * (float)c.m.n_tris) % c.m.n_tris;
            orgs[i] = (i % 2 == 0) ? rnd_in(gr_v3(-4.0f, -3.0f, 3.0f), gr_v3(4.0f, 4.0f, 14.0f))
                                   : rnd_on_tri(&c.m, t);
            tmax[i] = (i % 3 == 0) ? INFINITY : 20.0f * gr_test_rnd();
        }
        gr_bvh_occluded_dir(tb.bvh, d, orgs, tmin, tmax, N, out);
        for (i = 0; i < N; i++) {
            gr_ray r = gr_test_ray(orgs[i], d, tmin, tmax[i]);
            assert_int_equal(out[i], gr_bvh_occluded(tb.bvh, &r));
            assert_int_equal(out[i], gr_mesh_occluded(&c.m, &r));
        }
        /* One origin, many directions. */
        o = (k % 2 == 0) ? rnd_in(gr_v3(-4.0f, -3.0f, 3.0f), gr_v3(4.0f, 4.0f, 14.0f))
                         : rnd_on_tri(&c.m, (uint32_t)k * 97u);
        for (i = 0; i < N; i++) {
            dirs[i] = rnd_dir();
            if (i % 100 == 0) {
                dirs[i] = gr_v3(0.0f, 0.0f, (i % 200 == 0) ? 0.0f : -1.0f);
            }
        }
        gr_bvh_occluded_org(tb.bvh, o, dirs, tmin, tmax[k], N, out);
        for (i = 0; i < N; i++) {
            gr_ray r = gr_test_ray(o, dirs[i], tmin, tmax[k]);
            assert_int_equal(out[i], gr_bvh_occluded(tb.bvh, &r));
            assert_int_equal(out[i], gr_mesh_occluded(&c.m, &r));
        }
    }
    /* NULL arrays: out all zero; n = 0 and NULL out: nothing happens. */
    memset(out, 7, N);
    gr_bvh_occluded_dir(tb.bvh, gr_v3(0.0f, 1.0f, 0.0f), NULL, 0.0f, tmax, 4, out);
    assert_int_equal(out[0] + out[1] + out[2] + out[3], 0);
    memset(out, 7, N);
    gr_bvh_occluded_org(NULL, gr_v3(0.0f, 1.0f, 0.0f), dirs, 0.0f, 1.0f, 4, out);
    assert_int_equal(out[0] + out[1] + out[2] + out[3], 0);
    gr_bvh_occluded_dir(tb.bvh, gr_v3(0.0f, 1.0f, 0.0f), orgs, 0.0f, tmax, 0, NULL);
    gr_bvh_occluded_org(tb.bvh, gr_v3(0.0f, 1.0f, 0.0f), dirs, 0.0f, 1.0f, 5, NULL);
    tbvh_free(&tb);
    cave_free(&c);
    free(orgs);
    free(dirs);
    free(tmax);
    free(out);
}

/* An icosphere (as in test_mesh.c): the icosahedron split `levels` times,
 * new vertices pushed to the unit sphere in double and rounded. */
typedef struct ico {
    gr_vec3 v[12000];
    uint32_t idx[3 * 20480];
    uint32_t nv, nt;
} ico;

static uint32_t ico_mid(ico *s, uint32_t a, uint32_t b, uint32_t *ca, uint32_t *cb, uint32_t *cm,
                        uint32_t *head, uint32_t *next, uint32_t *n_cache)
{
    uint32_t lo = (a < b) ? a : b, hi = (a < b) ? b : a, k;
    gr_vec3 p;
    double l;
    for (k = head[lo]; k != UINT32_MAX; k = next[k]) {
        if (cb[k] == hi) {
            return cm[k];
        }
    }
    p = gr_v3_scale(gr_v3_add(s->v[a], s->v[b]), 0.5f);
    l = sqrt(((double)p.x * (double)p.x) + ((double)p.y * (double)p.y) + ((double)p.z * (double)p.z));
    s->v[s->nv] = gr_v3((float)((double)p.x / l), (float)((double)p.y / l), (float)((double)p.z / l));
    k = (*n_cache)++;
    ca[k] = lo;
    cb[k] = hi;
    cm[k] = s->nv;
    next[k] = head[lo];
    head[lo] = k;
    return s->nv++;
}

static void make_ico(ico *s, int levels)
{
    static const uint32_t faces[20][3] = {
        {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},  {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    static uint32_t tmp[3 * 20480], ca[40000], cb[40000], cm[40000], head[12000], next[40000];
    const double g = (1.0 + sqrt(5.0)) / 2.0, sc = 1.0 / sqrt(1.0 + g * g);
    const double base[12][3] = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                                {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
    uint32_t i;
    int l;
    s->nv = 12;
    for (i = 0; i < 12; i++) {
        s->v[i] = gr_v3((float)(base[i][0] * sc), (float)(base[i][1] * sc), (float)(base[i][2] * sc));
    }
    s->nt = 20;
    memcpy(s->idx, faces, sizeof faces);
    for (l = 0; l < levels; l++) {
        uint32_t nt = 0, n_cache = 0;
        for (i = 0; i < 12000; i++) {
            head[i] = UINT32_MAX;
        }
        for (i = 0; i < s->nt; i++) {
            uint32_t a = s->idx[3 * i], b = s->idx[3 * i + 1], c = s->idx[3 * i + 2];
            uint32_t ab = ico_mid(s, a, b, ca, cb, cm, head, next, &n_cache);
            uint32_t bc = ico_mid(s, b, c, ca, cb, cm, head, next, &n_cache);
            uint32_t ac = ico_mid(s, a, c, ca, cb, cm, head, next, &n_cache);
            uint32_t t4[12] = {a, ab, ac, b, bc, ab, c, ac, bc, ab, bc, ac};
            memcpy(tmp + 3 * nt, t4, sizeof t4);
            nt += 4;
        }
        memcpy(s->idx, tmp, 3 * nt * sizeof(uint32_t));
        s->nt = nt;
    }
}

/* Rays from inside (the centre and off-centre points) and from outside
 * toward every vertex, every edge midpoint and random points on edges of a
 * closed sphere of 5120 triangles: none may slip through the tree. */
static void test_watertight_sphere(void **state)
{
    static ico s;
    gr_mesh m;
    tbvh tb;
    uint32_t i;
    int c;
    long shot = 0;
    const gr_vec3 centres[3] = {{0.0f, 0.0f, 0.0f}, {0.21f, -0.13f, 0.07f}, {-0.4f, 0.3f, 0.25f}};
    (void)state;
    make_ico(&s, 4);
    assert_int_equal(s.nt, 5120u);
    assert_int_equal(s.nv, 2562u);
    for (i = 0; i < s.nv; i++) {
        /* Centred off the origin, radius not 1: rounded coordinates. */
        s.v[i] = gr_v3_add(gr_v3(3.0f, -1.0f, 7.0f), gr_v3_scale(s.v[i], 2.5f));
    }
    m.verts = s.v;
    m.idx = s.idx;
    m.n_verts = s.nv;
    m.n_tris = s.nt;
    tbvh_build(&tb, &m, NULL);
    gr_test_seed(16u);
    for (c = 0; c < 3; c++) {
        gr_vec3 o = gr_v3_add(gr_v3(3.0f, -1.0f, 7.0f), gr_v3_scale(centres[c], 2.5f));
        for (i = 0; i < s.nt * 3u; i++) {
            uint32_t t = i / 3u, e = i % 3u;
            gr_vec3 a = s.v[s.idx[3 * t + e]], b = s.v[s.idx[3 * t + (e + 1) % 3]];
            gr_vec3 targets[3];
            int k;
            targets[0] = a;                                        /* a vertex */
            targets[1] = gr_v3_scale(gr_v3_add(a, b), 0.5f);       /* an edge midpoint */
            targets[2] = gr_v3_madd(a, gr_v3_sub(b, a), gr_test_rnd()); /* on the edge */
            for (k = 0; k < 3; k++) {
                gr_vec3 d = gr_v3_sub(targets[k], o);
                gr_ray r = gr_test_ray(o, d, 0.0f, INFINITY);
                gr_hit h;
                if (gr_bvh_occluded(tb.bvh, &r) != 1 || gr_bvh_intersect(tb.bvh, &r, &h) != 1) {
                    fail_msg("ray from inside slipped through (tri %u edge %u kind %d)",
                             (unsigned)t, (unsigned)e, k);
                }
                /* From outside, back through the target. */
                r = gr_test_ray(gr_v3_madd(o, d, 4.0f), gr_v3_scale(d, -1.0f), 0.0f, INFINITY);
                if (gr_bvh_occluded(tb.bvh, &r) != 1 || gr_bvh_intersect(tb.bvh, &r, &h) != 1) {
                    fail_msg("ray from outside slipped through (tri %u edge %u kind %d)",
                             (unsigned)t, (unsigned)e, k);
                }
                if (k == 2 && (i % 8u) == 0u) {
                    check_ray(&m, tb.bvh, &r);
                }
                shot += 2;
            }
        }
    }
    assert_true(shot > 90000);
    tbvh_free(&tb);
}

static void test_determinism(void **state)
{
    cave_fix c;
    tbvh a, b;
    gr_bvh_stats st;
    uint64_t h;
    (void)state;
    cave_make(&c);
    tbvh_build(&a, &c.m, NULL);
    tbvh_build(&b, &c.m, NULL);
    assert_int_equal(a.tree_bytes, b.tree_bytes);
    assert_memory_equal(a.bvh, b.bvh, a.tree_bytes);
    gr_bvh_get_stats(a.bvh, &st);
    assert_int_equal(st.tree_bytes, a.tree_bytes);
    h = fnv1a(a.bvh, a.tree_bytes);
    if (h != CAVE_TREE_CHECKSUM) {
        fail_msg("cave tree checksum 0x%016llx, pinned 0x%016llx (%u nodes)", (unsigned long long)h,
                 (unsigned long long)CAVE_TREE_CHECKSUM, (unsigned)st.n_nodes);
    }
    tbvh_free(&a);
    tbvh_free(&b);
    cave_free(&c);
}

static void test_sizes_and_errors(void **state)
{
    gr_bvh_config cfg = gr_bvh_config_default(), bad;
    size_t tb = 1, sb = 1, prev_t = 0, prev_s = 0;
    gr_error err;
    gr_bvh *out = (gr_bvh *)&err;
    uint32_t n;
    static const int bad_cfg[][2] = {{3, 4}, {65, 4}, {16, 0}, {16, 17}, {-1, 4}};
    size_t k;
    (void)state;
    assert_int_equal(cfg.bins, 16);
    assert_int_equal(cfg.max_leaf_tris, 6);
    /* NULL config = defaults. */
    {
        size_t t2, s2;
        assert_int_equal(gr_bvh_build_size(1000, NULL, &tb, &sb, &err), GR_OK);
        assert_int_equal(gr_bvh_build_size(1000, &cfg, &t2, &s2, NULL), GR_OK);
        assert_int_equal(tb, t2);
        assert_int_equal(sb, s2);
    }
    /* Monotonic in n, and at most 64 bytes per triangle (defaults) once
     * the 64-byte header is spread thin. */
    for (n = 0; n < 3000; n += (n < 100) ? 1u : 37u) {
        assert_int_equal(gr_bvh_build_size(n, NULL, &tb, &sb, NULL), GR_OK);
        assert_true(tb >= prev_t);
        assert_true(sb >= prev_s);
        if (n >= 16) {
            assert_true(tb <= 64u * (size_t)n);
        }
        prev_t = tb;
        prev_s = sb;
    }
    assert_int_equal(gr_bvh_build_size(1u << 28, NULL, &tb, &sb, NULL),
                     (sizeof(size_t) >= 8) ? GR_OK : GR_ERANGE);
    assert_int_equal(gr_bvh_build_size((1u << 28) + 1u, NULL, &tb, &sb, &err), GR_ERANGE);
    assert_int_equal(err.code, GR_ERANGE);
    assert_int_equal(tb, 0);
    for (k = 0; k < sizeof bad_cfg / sizeof bad_cfg[0]; k++) {
        bad.bins = bad_cfg[k][0];
        bad.max_leaf_tris = bad_cfg[k][1];
        assert_int_equal(gr_bvh_build_size(10, &bad, &tb, &sb, &err), GR_EINVAL);
        assert_true(strlen(err.msg) > 0);
    }
    /* Build errors. */
    {
        gr_vec3 v[4] = {{0.0f, 0.0f, 0.0f}, {1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f}, {0.0f, 0.0f, 1.0f}};
        uint32_t idx[6] = {0, 1, 2, 0, 2, 3};
        gr_mesh m = {v, idx, 4, 2};
        void *raw, *scr;
        unsigned char *tree;
        gr_ray r = gr_test_ray(gr_v3(0.2f, 0.2f, 1.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, INFINITY);
        gr_hit h;
        assert_int_equal(gr_bvh_build_size(2, NULL, &tb, &sb, NULL), GR_OK);
        raw = malloc(tb + 32);
        scr = malloc(sb + 16);
        tree = align16(raw);
        assert_int_equal(gr_bvh_build(NULL, NULL, tree, tb, scr, sb, &out, &err), GR_EINVAL);
        assert_null(out);
        out = (gr_bvh *)&err;
        assert_int_equal(gr_bvh_build(&m, NULL, NULL, tb, scr, sb, &out, &err), GR_EINVAL);
        assert_null(out);
        assert_int_equal(gr_bvh_build(&m, NULL, tree, tb, NULL, sb, &out, &err), GR_EINVAL);
        assert_int_equal(gr_bvh_build(&m, NULL, tree, tb, scr, sb, NULL, &err), GR_EINVAL);
        assert_int_equal(gr_bvh_build(&m, NULL, tree + 8, tb, scr, sb, &out, &err), GR_EINVAL);
        assert_non_null(strstr(err.msg, "misaligned"));
        assert_int_equal(gr_bvh_build(&m, NULL, tree, tb, (char *)scr + 4, sb, &out, &err),
                         GR_EINVAL);
        assert_int_equal(gr_bvh_build(&m, NULL, tree, tb - 1, scr, sb, &out, &err), GR_EINVAL);
        assert_non_null(strstr(err.msg, "too short"));
        assert_int_equal(gr_bvh_build(&m, NULL, tree, tb, scr, sb - 1, &out, &err), GR_EINVAL);
        bad.bins = 2;
        bad.max_leaf_tris = 4;
        assert_int_equal(gr_bvh_build(&m, &bad, tree, tb, scr, sb, &out, &err), GR_EINVAL);
        assert_null(out);
        v[3].y = NAN; /* gr_mesh_validate rejects it */
        assert_int_equal(gr_bvh_build(&m, NULL, tree, tb, scr, sb, &out, &err), GR_EINVAL);
        assert_null(out);
        v[3].y = 0.0f;
        idx[5] = 4; /* out of range */
        assert_int_equal(gr_bvh_build(&m, NULL, tree, tb, scr, sb, &out, &err), GR_EINVAL);
        assert_null(out);
        idx[5] = 3;
        assert_int_equal(gr_bvh_build(&m, NULL, tree, tb, scr, sb, &out, &err), GR_OK);
        assert_ptr_equal(out, tree);
        assert_int_equal(err.code, GR_OK);
        /* The mesh may go away: the tree holds copies. */
        memset(v, 0, sizeof v);
        memset(idx, 0, sizeof idx);
        assert_int_equal(gr_bvh_intersect(out, &r, &h), 1);
        assert_true(h.t == 1.0f);
        assert_int_equal(h.prim, 0u);
        free(raw);
        free(scr);
    }
    /* An empty mesh (even with NULL arrays) gives a BVH that hits nothing. */
    {
        gr_mesh m = {NULL, NULL, 0, 0};
        gr_bvh_stats st;
        void *raw;
        uint64_t scratch_word;
        gr_ray r = gr_test_ray(gr_v3(0.0f, 0.0f, 0.0f), gr_v3(0.0f, 0.0f, 1.0f), -INFINITY, INFINITY);
        gr_hit h;
        uint8_t o1 = 9;
        assert_int_equal(gr_bvh_build_size(0, NULL, &tb, &sb, NULL), GR_OK);
        raw = malloc(tb + 16);
        assert_true(sb <= 8192);
        {
            static uint64_t scr[1024];
            assert_int_equal(gr_bvh_build(&m, NULL, align16(raw), tb, scr, sb, &out, &err), GR_OK);
        }
        (void)scratch_word;
        assert_int_equal(gr_bvh_intersect(out, &r, &h), 0);
        assert_int_equal(gr_bvh_occluded(out, &r), 0);
        gr_bvh_occluded_org(out, r.org, &r.dir, 0.0f, INFINITY, 1, &o1);
        assert_int_equal(o1, 0);
        gr_bvh_get_stats(out, &st);
        assert_int_equal(st.n_tris, 0u);
        assert_int_equal(st.n_nodes, 0u);
        gr_bvh_get_stats(NULL, &st);
        assert_int_equal(st.n_nodes, 0u);
        gr_bvh_get_stats(out, NULL);
        free(raw);
    }
}

/* A noisy terrain of w x w quads (2 w^2 triangles). */
static gr_mesh make_terrain(uint32_t w, gr_vec3 *v, uint32_t *idx)
{
    gr_mesh m;
    uint32_t i, j, t = 0;
    for (j = 0; j <= w; j++) {
        for (i = 0; i <= w; i++) {
            float x = (float)i / (float)w * 100.0f, z = (float)j / (float)w * 100.0f;
            float y = 3.0f * sinf(x * 0.13f) * cosf(z * 0.11f) + gr_test_rnds() * 0.3f;
            v[j * (w + 1) + i] = gr_v3(x, y, z);
        }
    }
    for (j = 0; j < w; j++) {
        for (i = 0; i < w; i++) {
            uint32_t a = j * (w + 1) + i, b = a + 1, c = a + w + 1, d = c + 1;
            idx[3 * t] = a; idx[3 * t + 1] = c; idx[3 * t + 2] = b; t++;
            idx[3 * t] = b; idx[3 * t + 1] = c; idx[3 * t + 2] = d; t++;
        }
    }
    m.verts = v;
    m.idx = idx;
    m.n_verts = (w + 1) * (w + 1);
    m.n_tris = t;
    return m;
}

static void test_stats(void **state)
{
    cave_fix c;
    tbvh tb;
    gr_bvh_stats st;
    uint32_t w = 256;
    gr_vec3 *v = malloc((w + 1) * (w + 1) * sizeof *v);
    uint32_t *idx = malloc(6 * w * w * sizeof *idx);
    gr_mesh m;
    int i;
    (void)state;
    cave_make(&c);
    tbvh_build(&tb, &c.m, NULL);
    gr_bvh_get_stats(tb.bvh, &st);
    assert_int_equal(st.n_tris, c.m.n_tris);
    assert_int_equal(st.n_nodes, 2u * st.n_leaves - 1u);
    assert_true(st.n_leaves >= 1u && st.n_leaves <= c.m.n_tris / 3u);
    assert_true(st.max_depth >= 8u && st.max_depth < 64u);
    assert_true(st.tree_bytes <= 64u * (size_t)c.m.n_tris);
    assert_true(st.sah_cost > 1.0 && st.sah_cost < 200.0);
    print_message("cave: %u tris, %u nodes, %u leaves, depth %u, %.2f bytes/tri, SAH %.2f\n",
                  (unsigned)st.n_tris, (unsigned)st.n_nodes, (unsigned)st.n_leaves,
                  (unsigned)st.max_depth, (double)st.tree_bytes / (double)st.n_tris, st.sah_cost);
    tbvh_free(&tb);
    cave_free(&c);

    gr_test_seed(17u);
    m = make_terrain(w, v, idx);
    tbvh_build(&tb, &m, NULL);
    gr_bvh_get_stats(tb.bvh, &st);
    assert_int_equal(st.n_tris, 2u * w * w);
    assert_true(st.tree_bytes <= 64u * (size_t)st.n_tris);
    assert_true(st.max_depth < 64u);
    print_message("terrain: %u tris, %u nodes, %u leaves, depth %u, %.2f bytes/tri, SAH %.2f\n",
                  (unsigned)st.n_tris, (unsigned)st.n_nodes, (unsigned)st.n_leaves,
                  (unsigned)st.max_depth, (double)st.tree_bytes / (double)st.n_tris, st.sah_cost);
    /* A few hundred rays against the oracle on the big mesh too. */
    for (i = 0; i < 300; i++) {
        gr_ray r = gr_test_ray(gr_v3(50.0f + 60.0f * gr_test_rnds(), 10.0f * gr_test_rnd(),
                                     50.0f + 60.0f * gr_test_rnds()),
                               rnd_dir(), 0.0f, (i % 2) ? INFINITY : 30.0f);
        check_ray(&m, tb.bvh, &r);
    }
    tbvh_free(&tb);
    free(v);
    free(idx);
}

static void test_ray_count(void **state)
{
    (void)state;
    /* The brief: at least 10^5 rays against the oracle in all. */
    print_message("%ld rays checked against the exhaustive loops\n", n_checked);
    assert_true(n_checked >= 100000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_soups),
        cmocka_unit_test(test_configs),
        cmocka_unit_test(test_degenerate_centroids),
        cmocka_unit_test(test_tiny_direction),
        cmocka_unit_test(test_collapse_fallback),
        cmocka_unit_test(test_cave),
        cmocka_unit_test(test_batch),
        cmocka_unit_test(test_watertight_sphere),
        cmocka_unit_test(test_determinism),
        cmocka_unit_test(test_sizes_and_errors),
        cmocka_unit_test(test_stats),
        cmocka_unit_test(test_ray_count),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
