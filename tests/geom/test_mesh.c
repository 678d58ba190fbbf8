/*
 * test_mesh.c - the watertight ray/triangle test and the mesh loops.
 *
 * Exact hits on simple triangles (t, u, v with binary-fraction values are
 * exact), the documented edge cases (degenerate triangles, NaN/inf/zero
 * directions, empty meshes, inclusive tmin/tmax, double-sidedness, ties),
 * agreement with a double-precision reference away from edges, closest vs
 * any-hit vs per-triangle agreement, and watertightness: rays aimed
 * exactly at shared edges and vertices of closed meshes (a subdivided cube
 * with exact coordinates, an icosphere with rounded ones) never slip
 * through. Random numbers come from gr_hash64, so every run is the same.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "grotto/geom.h"
#include "gr_test.h"


static const gr_vec3 TA = {0.0f, 0.0f, 0.0f}, TB = {1.0f, 0.0f, 0.0f}, TC = {0.0f, 1.0f, 0.0f};

/* ---- single triangle ------------------------------------------------------ */

static void test_hit_exact(void **state)
{
    gr_hit h;
    gr_ray r = gr_test_ray(gr_v3(0.25f, 0.25f, 5.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, 100.0f);
    (void)state;
    h.prim = 77u;
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 1);
    assert_true(h.t == 5.0f);
    assert_true(h.u == 0.25f);
    assert_true(h.v == 0.25f);
    assert_int_equal(h.prim, 77u); /* left alone */

    /* t is in units of |dir|. */
    r.dir = gr_v3(0.0f, 0.0f, -2.0f);
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 1);
    assert_true(h.t == 2.5f);

    /* u belongs to vertex 1 (b), v to vertex 2 (c). */
    r = gr_test_ray(gr_v3(0.5f, 0.125f, -3.0f), gr_v3(0.0f, 0.0f, 1.0f), 0.0f, 100.0f);
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 1);
    assert_true(h.t == 3.0f);
    assert_true(h.u == 0.5f);
    assert_true(h.v == 0.125f);

    /* Along each major axis, both signs (the permutations of the shear). */
    {
        gr_vec3 a = gr_v3(0.0f, -1.0f, -1.0f), b = gr_v3(0.0f, 1.0f, -1.0f), c = gr_v3(0.0f, 0.0f, 1.0f);
        r = gr_test_ray(gr_v3(-4.0f, 0.0f, 0.0f), gr_v3(1.0f, 0.0f, 0.0f), 0.0f, 100.0f);
        assert_int_equal(gr_ray_triangle(&r, a, b, c, &h), 1);
        assert_true(h.t == 4.0f);
        r = gr_test_ray(gr_v3(4.0f, 0.0f, 0.0f), gr_v3(-1.0f, 0.0f, 0.0f), 0.0f, 100.0f);
        assert_int_equal(gr_ray_triangle(&r, a, b, c, &h), 1);
        assert_true(h.t == 4.0f);
        assert_true(h.u == 0.25f && h.v == 0.5f);
    }
    {
        gr_vec3 a = gr_v3(-1.0f, 0.0f, -1.0f), b = gr_v3(1.0f, 0.0f, -1.0f), c = gr_v3(0.0f, 0.0f, 1.0f);
        r = gr_test_ray(gr_v3(0.0f, 7.0f, 0.0f), gr_v3(0.0f, -0.5f, 0.0f), 0.0f, 100.0f);
        assert_int_equal(gr_ray_triangle(&r, a, b, c, &h), 1);
        assert_true(h.t == 14.0f);
        r = gr_test_ray(gr_v3(0.0f, -7.0f, 0.0f), gr_v3(0.0f, 0.5f, 0.0f), 0.0f, 100.0f);
        assert_int_equal(gr_ray_triangle(&r, a, b, c, &h), 1);
        assert_true(h.t == 14.0f);
    }
    /* hit may be NULL. */
    r = gr_test_ray(gr_v3(0.25f, 0.25f, 5.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, 100.0f);
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, NULL), 1);
}

static void test_miss(void **state)
{
    gr_hit h;
    gr_ray r;
    (void)state;
    /* Beside the triangle, beyond the hypotenuse. */
    r = gr_test_ray(gr_v3(0.6f, 0.6f, 5.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, 100.0f);
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 0);
    r = gr_test_ray(gr_v3(-0.1f, 0.5f, 5.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, 100.0f);
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 0);
    /* Pointing away: the plane is at t = -5. */
    r = gr_test_ray(gr_v3(0.25f, 0.25f, 5.0f), gr_v3(0.0f, 0.0f, 1.0f), 0.0f, 100.0f);
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 0);
    /* ... unless tmin allows negative t. */
    r.tmin = -100.0f;
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 1);
    assert_true(h.t == -5.0f);
    /* Parallel to the plane, in it and above it. */
    r = gr_test_ray(gr_v3(-1.0f, 0.25f, 0.0f), gr_v3(1.0f, 0.0f, 0.0f), 0.0f, 100.0f);
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 0);
    r = gr_test_ray(gr_v3(-1.0f, 0.25f, 1.0f), gr_v3(1.0f, 0.0f, 0.0f), 0.0f, 100.0f);
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 0);
    /* NULL ray. */
    assert_int_equal(gr_ray_triangle(NULL, TA, TB, TC, &h), 0);
}

static void test_double_sided(void **state)
{
    gr_hit h1, h2;
    gr_ray up = gr_test_ray(gr_v3(0.25f, 0.5f, -2.0f), gr_v3(0.0f, 0.0f, 1.0f), 0.0f, 10.0f);
    gr_ray down = gr_test_ray(gr_v3(0.25f, 0.5f, 2.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, 10.0f);
    (void)state;
    /* Both windings, from both sides. */
    assert_int_equal(gr_ray_triangle(&up, TA, TB, TC, &h1), 1);
    assert_int_equal(gr_ray_triangle(&down, TA, TB, TC, &h2), 1);
    assert_true(h1.t == 2.0f && h2.t == 2.0f);
    assert_true(h1.u == h2.u && h1.v == h2.v);
    assert_int_equal(gr_ray_triangle(&up, TA, TC, TB, &h1), 1);
    assert_int_equal(gr_ray_triangle(&down, TA, TC, TB, &h2), 1);
    assert_true(h1.t == 2.0f && h2.t == 2.0f);
    assert_true(h1.u == 0.5f && h1.v == 0.25f); /* b and c swapped */
}

static void test_tmin_tmax_inclusive(void **state)
{
    gr_hit h;
    gr_ray r = gr_test_ray(gr_v3(0.25f, 0.25f, 5.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, 5.0f);
    (void)state;
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 1);
    assert_true(h.t == 5.0f);
    r.tmax = nextafterf(5.0f, 0.0f);
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 0);
    r.tmin = 5.0f;
    r.tmax = 5.0f; /* a zero-length segment exactly at the hit */
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 1);
    r.tmin = nextafterf(5.0f, 10.0f);
    r.tmax = 10.0f;
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 0);
    /* An empty segment (tmin > tmax) hits nothing. */
    r.tmin = 6.0f;
    r.tmax = 4.0f;
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 0);
    /* NaN bounds hit nothing. */
    r.tmin = 0.0f;
    r.tmax = nanf("");
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 0);
    r.tmin = nanf("");
    r.tmax = 10.0f;
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 0);
    /* An infinite tmax is fine. */
    r.tmin = 0.0f;
    r.tmax = INFINITY;
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 1);
}

static void test_degenerate_triangles(void **state)
{
    gr_hit h;
    gr_ray r;
    (void)state;
    /* Collinear vertices, the ray through the segment they span. */
    r = gr_test_ray(gr_v3(1.0f, 0.0f, 5.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, 100.0f);
    assert_int_equal(gr_ray_triangle(&r, gr_v3(0.0f, 0.0f, 0.0f), gr_v3(1.0f, 0.0f, 0.0f),
                                     gr_v3(2.0f, 0.0f, 0.0f), &h),
                     0);
    r = gr_test_ray(gr_v3(0.5f, 0.0f, 5.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, 100.0f);
    assert_int_equal(gr_ray_triangle(&r, gr_v3(0.0f, 0.0f, 0.0f), gr_v3(1.0f, 0.0f, 0.0f),
                                     gr_v3(1.0f, 0.0f, 0.0f), &h),
                     0);
    /* All three vertices the same point, the ray through it. */
    r = gr_test_ray(gr_v3(0.0f, 0.0f, 5.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, 100.0f);
    assert_int_equal(gr_ray_triangle(&r, TA, TA, TA, &h), 0);
    /* A triangle seen exactly edge-on is no hit either. */
    r = gr_test_ray(gr_v3(0.25f, -1.0f, 0.0f), gr_v3(0.0f, 1.0f, 0.0f), 0.0f, 100.0f);
    assert_int_equal(gr_ray_triangle(&r, TA, TB, TC, &h), 0);
}

static void test_bad_rays(void **state)
{
    gr_hit h;
    gr_ray r;
    gr_vec3 bad[] = {
        {0.0f, 0.0f, 0.0f},       {-0.0f, 0.0f, -0.0f},     {NAN, 0.0f, -1.0f},
        {0.0f, NAN, -1.0f},       {0.0f, 0.0f, NAN},        {INFINITY, 0.0f, -1.0f},
        {0.0f, 0.0f, -INFINITY},  {NAN, NAN, NAN},
    };
    size_t i;
    gr_vec3 v[3] = {{-1.0f, -1.0f, 0.0f}, {1.0f, -1.0f, 0.0f}, {0.0f, 1.0f, 0.0f}};
    uint32_t idx[3] = {0u, 1u, 2u};
    gr_mesh m;
    (void)state;
    m.verts = v;
    m.idx = idx;
    m.n_verts = 3u;
    m.n_tris = 1u;
    for (i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        r = gr_test_ray(gr_v3(0.0f, 0.0f, 5.0f), bad[i], 0.0f, INFINITY);
        assert_int_equal(gr_ray_triangle(&r, v[0], v[1], v[2], &h), 0);
        assert_int_equal(gr_mesh_intersect(&m, &r, &h), 0);
        assert_int_equal(gr_mesh_occluded(&m, &r), 0);
    }
    /* A NaN or infinite origin. */
    r = gr_test_ray(gr_v3(NAN, 0.0f, 5.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, INFINITY);
    assert_int_equal(gr_ray_triangle(&r, v[0], v[1], v[2], &h), 0);
    r = gr_test_ray(gr_v3(0.0f, INFINITY, 5.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, INFINITY);
    assert_int_equal(gr_ray_triangle(&r, v[0], v[1], v[2], &h), 0);
    /* A tiny but nonzero direction is fine. */
    r = gr_test_ray(gr_v3(0.0f, 0.0f, 5.0f), gr_v3(0.0f, 0.0f, -1e-20f), 0.0f, INFINITY);
    assert_int_equal(gr_ray_triangle(&r, v[0], v[1], v[2], &h), 1);
    assert_true(fabsf(h.t - 5e20f) < 5e14f);
    /* A NaN vertex makes its triangle miss. */
    r = gr_test_ray(gr_v3(0.0f, 0.0f, 5.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, INFINITY);
    assert_int_equal(gr_ray_triangle(&r, v[0], v[1], gr_v3(0.0f, NAN, 0.0f), &h), 0);
}

/* ---- a double-precision reference ------------------------------------------ */

/* Moller-Trumbore in double: returns 1 with t, u, v and the smallest
 * distance of (u, v, w) from the triangle's boundary. */
static int ref_hit(gr_ray r, gr_vec3 a, gr_vec3 b, gr_vec3 c, double *t, double *u, double *v,
                   double *margin)
{
    double e1[3] = {(double)b.x - (double)a.x, (double)b.y - (double)a.y, (double)b.z - (double)a.z};
    double e2[3] = {(double)c.x - (double)a.x, (double)c.y - (double)a.y, (double)c.z - (double)a.z};
    double d[3] = {(double)r.dir.x, (double)r.dir.y, (double)r.dir.z};
    double s[3] = {(double)r.org.x - (double)a.x, (double)r.org.y - (double)a.y,
                   (double)r.org.z - (double)a.z};
    double p[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
    double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
    double q[3], w;
    if (det == 0.0) {
        return 0;
    }
    *u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
    q[0] = s[1] * e1[2] - s[2] * e1[1];
    q[1] = s[2] * e1[0] - s[0] * e1[2];
    q[2] = s[0] * e1[1] - s[1] * e1[0];
    *v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
    *t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
    w = 1.0 - *u - *v;
    *margin = fmin(w, fmin(*u, *v));
    return *margin >= 0.0;
}

static gr_vec3 rnd_vec(float s) { return gr_v3(gr_test_rnds() * s, gr_test_rnds() * s, gr_test_rnds() * s); }

static void test_against_reference(void **state)
{
    int i, hits = 0, misses = 0;
    (void)state;
    gr_test_seed(1000u);
    for (i = 0; i < 200000; i++) {
        gr_vec3 a = rnd_vec(2.0f), b = rnd_vec(2.0f), c = rnd_vec(2.0f);
        gr_vec3 o = rnd_vec(5.0f);
        gr_vec3 target = gr_v3_add(rnd_vec(1.5f), gr_v3_scale(gr_v3_add(a, gr_v3_add(b, c)), 1.0f / 3.0f));
        gr_ray r = gr_test_ray(o, gr_v3_sub(target, o), 0.0f, INFINITY);
        double t = 0.0, u = 0.0, v = 0.0, margin = 0.0;
        int ref = ref_hit(r, a, b, c, &t, &u, &v, &margin);
        gr_hit h;
        int got = gr_ray_triangle(&r, a, b, c, &h);
        if (fabs(margin) < 1e-4 || (ref && t < 1e-4)) {
            continue; /* too close to an edge, or to the origin, to judge */
        }
        assert_int_equal(got, ref && t >= 0.0);
        if (got) {
            hits++;
            assert_true(fabs((double)h.t - t) <= 1e-4 * fmax(1.0, fabs(t)));
            assert_true(fabs((double)h.u - u) <= 1e-3);
            assert_true(fabs((double)h.v - v) <= 1e-3);
        } else {
            misses++;
        }
    }
    assert_true(hits > 10000);
    assert_true(misses > 10000);
}

/* ---- meshes ------------------------------------------------------------------ */

static void test_empty_and_null(void **state)
{
    gr_mesh m;
    gr_hit h;
    gr_ray r = gr_test_ray(gr_v3(0.0f, 0.0f, 5.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, INFINITY);
    gr_vec3 n[1];
    (void)state;
    memset(&m, 0, sizeof m);
    assert_int_equal(gr_mesh_intersect(&m, &r, &h), 0);
    assert_int_equal(gr_mesh_occluded(&m, &r), 0);
    assert_int_equal(gr_mesh_intersect(NULL, &r, &h), 0);
    assert_int_equal(gr_mesh_occluded(NULL, &r), 0);
    assert_int_equal(gr_mesh_intersect(&m, NULL, &h), 0);
    assert_int_equal(gr_mesh_occluded(&m, NULL), 0);
    assert_int_equal(gr_mesh_validate(&m, NULL), GR_OK);
    gr_mesh_vertex_normals(&m, n); /* nothing to do, must not crash */
    gr_mesh_vertex_normals(NULL, n);
}

/* A random triangle soup; closest hit, any hit and the per-triangle test
 * must agree, and ties must go to the lower index. */
static void test_closest_anyhit_agree(void **state)
{
    enum { NT = 64 };
    gr_vec3 v[3 * NT];
    uint32_t idx[3 * NT];
    gr_mesh m;
    int i, k, n_hit = 0;
    (void)state;
    gr_test_seed(77u);
    for (i = 0; i < NT; i++) {
        gr_vec3 c = rnd_vec(4.0f);
        for (k = 0; k < 3; k++) {
            v[3 * i + k] = gr_v3_add(c, rnd_vec(1.0f));
            idx[3 * i + k] = (uint32_t)(3 * i + k);
        }
    }
    m.verts = v;
    m.idx = idx;
    m.n_verts = 3 * NT;
    m.n_tris = NT;
    for (i = 0; i < 20000; i++) {
        gr_vec3 o = rnd_vec(8.0f);
        gr_ray r = gr_test_ray(o, gr_v3_sub(rnd_vec(3.0f), o), gr_test_rnd() * 0.3f, 0.5f + gr_test_rnd());
        gr_hit h;
        int got = gr_mesh_intersect(&m, &r, &h), any = gr_mesh_occluded(&m, &r);
        int best = -1;
        float best_t = 0.0f;
        for (k = 0; k < NT; k++) {
            gr_hit hk;
            if (gr_ray_triangle(&r, v[3 * k], v[3 * k + 1], v[3 * k + 2], &hk)
                && (best < 0 || hk.t < best_t)) {
                best = k;
                best_t = hk.t;
            }
        }
        assert_int_equal(got, best >= 0);
        assert_int_equal(any, got);
        if (got) {
            n_hit++;
            assert_int_equal(h.prim, (uint32_t)best);
            assert_true(h.t == best_t);
            assert_true(h.t >= r.tmin && h.t <= r.tmax);
        }
    }
    assert_true(n_hit > 1000);
}

static void test_ties_lower_index(void **state)
{
    /* Two copies of one triangle (the second with the other winding) and a
     * farther one first in the list. */
    gr_vec3 v[6] = {{0.0f, 0.0f, -3.0f}, {4.0f, 0.0f, -3.0f}, {0.0f, 4.0f, -3.0f},
                    {0.0f, 0.0f, 0.0f},  {1.0f, 0.0f, 0.0f},  {0.0f, 1.0f, 0.0f}};
    uint32_t idx[9] = {0, 1, 2, 3, 4, 5, 3, 5, 4};
    gr_mesh m;
    gr_hit h;
    gr_ray r = gr_test_ray(gr_v3(0.25f, 0.25f, 5.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, INFINITY);
    (void)state;
    m.verts = v;
    m.idx = idx;
    m.n_verts = 6;
    m.n_tris = 3;
    assert_int_equal(gr_mesh_intersect(&m, &r, &h), 1);
    assert_int_equal(h.prim, 1u);
    assert_true(h.t == 5.0f);
    assert_true(h.u == 0.25f && h.v == 0.25f);
    /* With tmax just short of the near pair, the far one. */
    r.tmax = 7.0f;
    assert_int_equal(gr_mesh_intersect(&m, &r, &h), 1);
    assert_int_equal(h.prim, 1u);
    r.tmin = 5.5f;
    r.tmax = 8.0f;
    assert_int_equal(gr_mesh_intersect(&m, &r, &h), 1);
    assert_int_equal(h.prim, 0u);
    assert_true(h.t == 8.0f); /* tmax inclusive in the loop too */
    r.tmax = 7.5f;
    assert_int_equal(gr_mesh_intersect(&m, &r, &h), 0);
    assert_int_equal(gr_mesh_occluded(&m, &r), 0);
}

/* ---- watertightness ---------------------------------------------------------- */

typedef struct test_mesh {
    gr_vec3 v[2048];
    uint32_t idx[3 * 4096];
    uint32_t nv, nt;
} test_mesh;

/* A cube [-1, 1]^3, each face an n x n grid of quads, vertices shared
 * across faces (exact coordinates: multiples of 2/n). Wound outward. */
static void make_cube(test_mesh *tm, int n)
{
    int f, i, j;
    tm->nv = 0;
    tm->nt = 0;
    for (f = 0; f < 6; f++) {
        int axis = f / 2;
        float sgn = (f % 2 == 0) ? 1.0f : -1.0f;
        for (j = 0; j <= n; j++) {
            for (i = 0; i <= n; i++) {
                float a = -1.0f + (2.0f * (float)i) / (float)n;
                float b = -1.0f + (2.0f * (float)j) / (float)n;
                gr_vec3 p;
                uint32_t k;
                /* (a, b) span the face with a x b = +axis. */
                if (axis == 0) {
                    p = gr_v3(sgn, a * sgn, b);
                } else if (axis == 1) {
                    p = gr_v3(b, sgn, a * sgn);
                } else {
                    p = gr_v3(a * sgn, b, sgn);
                }
                /* Share vertices with earlier faces: look the point up. */
                for (k = 0; k < tm->nv; k++) {
                    if (tm->v[k].x == p.x && tm->v[k].y == p.y && tm->v[k].z == p.z) {
                        break;
                    }
                }
                if (k == tm->nv) {
                    tm->v[tm->nv++] = p;
                }
            }
        }
    }
    /* Second pass: triangles by looking the grid points up again. */
    for (f = 0; f < 6; f++) {
        int axis = f / 2;
        float sgn = (f % 2 == 0) ? 1.0f : -1.0f;
        for (j = 0; j < n; j++) {
            for (i = 0; i < n; i++) {
                uint32_t q[4];
                int c;
                for (c = 0; c < 4; c++) {
                    int ii = i + ((c == 1 || c == 2) ? 1 : 0), jj = j + ((c >= 2) ? 1 : 0);
                    float a = -1.0f + (2.0f * (float)ii) / (float)n;
                    float b = -1.0f + (2.0f * (float)jj) / (float)n;
                    gr_vec3 p;
                    uint32_t k;
                    if (axis == 0) {
                        p = gr_v3(sgn, a * sgn, b);
                    } else if (axis == 1) {
                        p = gr_v3(b, sgn, a * sgn);
                    } else {
                        p = gr_v3(a * sgn, b, sgn);
                    }
                    for (k = 0; k < tm->nv; k++) {
                        if (tm->v[k].x == p.x && tm->v[k].y == p.y && tm->v[k].z == p.z) {
                            break;
                        }
                    }
                    q[c] = k;
                }
                tm->idx[3 * tm->nt + 0] = q[0];
                tm->idx[3 * tm->nt + 1] = q[1];
                tm->idx[3 * tm->nt + 2] = q[2];
                tm->nt++;
                tm->idx[3 * tm->nt + 0] = q[0];
                tm->idx[3 * tm->nt + 1] = q[2];
                tm->idx[3 * tm->nt + 2] = q[3];
                tm->nt++;
            }
        }
    }
}

/* An icosphere of radius r centred at c: the icosahedron, each triangle
 * split in four `levels` times, new vertices pushed to the sphere (so the
 * coordinates are rounded floats). Wound outward. */
static uint32_t ico_midpoint(test_mesh *tm, uint32_t a, uint32_t b, uint32_t *cache_a,
                             uint32_t *cache_b, uint32_t *cache_m, uint32_t *n_cache)
{
    uint32_t k;
    gr_vec3 p;
    double l;
    for (k = 0; k < *n_cache; k++) {
        if ((cache_a[k] == a && cache_b[k] == b) || (cache_a[k] == b && cache_b[k] == a)) {
            return cache_m[k];
        }
    }
    p = gr_v3_scale(gr_v3_add(tm->v[a], tm->v[b]), 0.5f);
    l = sqrt(((double)p.x * (double)p.x) + ((double)p.y * (double)p.y) + ((double)p.z * (double)p.z));
    p = gr_v3((float)((double)p.x / l), (float)((double)p.y / l), (float)((double)p.z / l));
    tm->v[tm->nv] = p;
    cache_a[*n_cache] = a;
    cache_b[*n_cache] = b;
    cache_m[*n_cache] = tm->nv;
    (*n_cache)++;
    return tm->nv++;
}

static void make_icosphere(test_mesh *tm, int levels, gr_vec3 centre, float radius)
{
    static const uint32_t faces[20][3] = {
        {0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
        {3, 8, 9},  {4, 9, 5},  {2, 4, 11},  {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    static uint32_t tmp[3 * 4096];
    static uint32_t ca[8192], cb[8192], cm[8192];
    const double g = (1.0 + sqrt(5.0)) / 2.0, s = 1.0 / sqrt(1.0 + g * g);
    double base[12][3] = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                          {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
    uint32_t i, l;
    tm->nv = 12;
    for (i = 0; i < 12; i++) {
        tm->v[i] = gr_v3((float)(base[i][0] * s), (float)(base[i][1] * s), (float)(base[i][2] * s));
    }
    tm->nt = 20;
    memcpy(tm->idx, faces, sizeof faces);
    for (l = 0; l < (uint32_t)levels; l++) {
        uint32_t nt = 0, n_cache = 0;
        for (i = 0; i < tm->nt; i++) {
            uint32_t a = tm->idx[3 * i], b = tm->idx[3 * i + 1], c = tm->idx[3 * i + 2];
            uint32_t ab = ico_midpoint(tm, a, b, ca, cb, cm, &n_cache);
            uint32_t bc = ico_midpoint(tm, b, c, ca, cb, cm, &n_cache);
            uint32_t ac = ico_midpoint(tm, a, c, ca, cb, cm, &n_cache);
            uint32_t t4[12] = {a, ab, ac, b, bc, ab, c, ac, bc, ab, bc, ac};
            memcpy(tmp + 3 * nt, t4, sizeof t4);
            nt += 4;
        }
        memcpy(tm->idx, tmp, 3 * nt * sizeof(uint32_t));
        tm->nt = nt;
    }
    for (i = 0; i < tm->nv; i++) {
        tm->v[i] = gr_v3_add(centre, gr_v3_scale(tm->v[i], radius));
    }
}

static gr_mesh as_mesh(const test_mesh *tm)
{
    gr_mesh m;
    m.verts = tm->v;
    m.idx = tm->idx;
    m.n_verts = tm->nv;
    m.n_tris = tm->nt;
    return m;
}

/* Rays aimed at points on shared edges and at shared vertices, from the
 * centre (inside) and from far outside along the same line; every one must
 * hit. Returns the number of rays shot. */
static int shoot_edges(const test_mesh *tm, gr_vec3 centre, int n_rays)
{
    gr_mesh m = as_mesh(tm);
    int i;
    for (i = 0; i < n_rays; i++) {
        uint32_t tri = (uint32_t)(gr_test_rnd() * (float)tm->nt) % tm->nt;
        uint32_t e = (uint32_t)(gr_test_rnd() * 3.0f) % 3u;
        gr_vec3 a = tm->v[tm->idx[3 * tri + e]], b = tm->v[tm->idx[3 * tri + (e + 1) % 3]];
        gr_vec3 p, d;
        gr_ray r;
        gr_hit h;
        float k;
        int kind = i % 4;
        if (kind == 0) {
            p = a; /* a shared vertex exactly */
        } else if (kind == 1) {
            p = gr_v3_scale(gr_v3_add(a, b), 0.5f); /* the midpoint (rounded) */
        } else {
            p = gr_v3_madd(a, gr_v3_sub(b, a), gr_test_rnd()); /* anywhere on the edge */
        }
        /* From inside. */
        d = gr_v3_sub(p, centre);
        k = (i % 2 == 1) ? 0.37f + gr_test_rnd() : 1.0f; /* a length that is not 1 */
        r = gr_test_ray(centre, gr_v3_scale(d, k), 0.0f, INFINITY);
        assert_int_equal(gr_mesh_occluded(&m, &r), 1);
        assert_int_equal(gr_mesh_intersect(&m, &r, &h), 1);
        /* From outside, through the centre: enters near p, at t = 2 / k. */
        r = gr_test_ray(gr_v3_madd(centre, d, 3.0f), gr_v3_scale(d, -k), 0.0f, INFINITY);
        if (gr_mesh_occluded(&m, &r) != 1 || gr_mesh_intersect(&m, &r, &h) != 1) {
            fail_msg("ray %d from outside slipped through (tri %u edge %u)", i, (unsigned)tri,
                     (unsigned)e);
        }
        assert_true(h.t * k > 1.5f && h.t * k < 2.5f);
    }
    return n_rays;
}

static void test_watertight_cube(void **state)
{
    static test_mesh tm;
    (void)state;
    make_cube(&tm, 4);
    assert_int_equal(tm.nv, 6 * 16 + 2); /* V - E + F = 2 for the grid cube: 98 */
    assert_int_equal(tm.nt, 6 * 32);
    gr_test_seed(5u);
    shoot_edges(&tm, gr_v3(0.0f, 0.0f, 0.0f), 50000);
    /* Off-centre origins too (the cube's edges are then not symmetric). */
    shoot_edges(&tm, gr_v3(0.3f, -0.2f, 0.1f), 20000);
    /* Exactly along the diagonals at the 8 corners, where every edge value
     * of the corner triangles is exactly zero in some coordinate. */
    {
        gr_mesh m = as_mesh(&tm);
        int c;
        for (c = 0; c < 8; c++) {
            gr_vec3 d = gr_v3((c & 1) ? 1.0f : -1.0f, (c & 2) ? 1.0f : -1.0f, (c & 4) ? 1.0f : -1.0f);
            gr_ray r = gr_test_ray(gr_v3(0.0f, 0.0f, 0.0f), d, 0.0f, INFINITY);
            gr_hit h;
            assert_int_equal(gr_mesh_intersect(&m, &r, &h), 1);
            assert_true(h.t == 1.0f);
        }
    }
}

static void test_watertight_icosphere(void **state)
{
    static test_mesh tm;
    gr_vec3 c = gr_v3(0.37f, -1.25f, 2.5f);
    (void)state;
    make_icosphere(&tm, 3, c, 1.7f);
    assert_int_equal(tm.nt, 1280);
    assert_int_equal(tm.nv, 642);
    gr_test_seed(9u);
    shoot_edges(&tm, c, 50000);
    /* And a dense sweep of directions from an off-centre point. */
    {
        gr_mesh m = as_mesh(&tm);
        gr_vec3 o = gr_v3_add(c, gr_v3(0.2f, 0.1f, -0.3f));
        int i;
        for (i = 0; i < 20000; i++) {
            gr_vec3 d = gr_v3(gr_test_rnds(), gr_test_rnds(), gr_test_rnds());
            gr_ray r = gr_test_ray(o, d, 0.0f, INFINITY);
            if (gr_v3_dot(d, d) == 0.0f) {
                continue;
            }
            assert_int_equal(gr_mesh_occluded(&m, &r), 1);
        }
    }
}

/* ---- normals -------------------------------------------------------------------- */

static void assert_vec_near(gr_vec3 a, gr_vec3 b, float tol)
{
    if (fabsf(a.x - b.x) > tol || fabsf(a.y - b.y) > tol || fabsf(a.z - b.z) > tol) {
        fail_msg("(%g, %g, %g) != (%g, %g, %g)", (double)a.x, (double)a.y, (double)a.z,
                 (double)b.x, (double)b.y, (double)b.z);
    }
}

static void test_vertex_normals(void **state)
{
    static test_mesh tm;
    static gr_vec3 n[2048];
    gr_mesh m;
    uint32_t i;
    (void)state;
    /* A plane: a 3 x 3 grid in y = 0 wound counter-clockwise from above,
     * plus one vertex on no triangle. */
    {
        gr_vec3 v[10];
        uint32_t idx[24], nt = 0, j;
        for (j = 0; j < 3; j++) {
            for (i = 0; i < 3; i++) {
                v[j * 3 + i] = gr_v3((float)i, 0.0f, -(float)j);
            }
        }
        v[9] = gr_v3(5.0f, 5.0f, 5.0f);
        for (j = 0; j < 2; j++) {
            for (i = 0; i < 2; i++) {
                uint32_t a = j * 3 + i;
                uint32_t q[6] = {a, a + 1, a + 4, a, a + 4, a + 3};
                memcpy(idx + 3 * nt, q, sizeof q);
                nt += 2;
            }
        }
        m.verts = v;
        m.idx = idx;
        m.n_verts = 10;
        m.n_tris = nt;
        gr_mesh_vertex_normals(&m, n);
        for (i = 0; i < 10; i++) {
            assert_vec_near(n[i], gr_v3(0.0f, 1.0f, 0.0f), 1e-6f);
        }
        /* Reversed winding: down (the unused vertex stays up). */
        for (i = 0; i < nt; i++) {
            uint32_t t = idx[3 * i + 1];
            idx[3 * i + 1] = idx[3 * i + 2];
            idx[3 * i + 2] = t;
        }
        gr_mesh_vertex_normals(&m, n);
        for (i = 0; i < 9; i++) {
            assert_vec_near(n[i], gr_v3(0.0f, -1.0f, 0.0f), 1e-6f);
        }
        assert_vec_near(n[9], gr_v3(0.0f, 1.0f, 0.0f), 0.0f);
    }
    /* A cube, one quad per face: corners get (+-1, +-1, +-1)/sqrt 3, and
     * every normal points outward (the cube is wound outward). */
    make_cube(&tm, 1);
    assert_int_equal(tm.nv, 8);
    m = as_mesh(&tm);
    gr_mesh_vertex_normals(&m, n);
    for (i = 0; i < tm.nv; i++) {
        gr_vec3 v = tm.v[i];
        /* A corner gets one or two triangles from each of its three faces
         * (it depends on the quad's diagonal), so only the octant is
         * certain. */
        assert_true(fabsf(sqrtf(n[i].x * n[i].x + n[i].y * n[i].y + n[i].z * n[i].z) - 1.0f) < 1e-6f);
        assert_true(n[i].x * v.x > 0.0f && n[i].y * v.y > 0.0f && n[i].z * v.z > 0.0f);
    }
    /* A subdivided cube: face-interior vertices get the face normal
     * exactly, edge vertices the average of the two faces. */
    make_cube(&tm, 4);
    m = as_mesh(&tm);
    gr_mesh_vertex_normals(&m, n);
    for (i = 0; i < tm.nv; i++) {
        gr_vec3 v = tm.v[i];
        int on = (fabsf(v.x) == 1.0f) + (fabsf(v.y) == 1.0f) + (fabsf(v.z) == 1.0f);
        if (on == 1) {
            gr_vec3 want = gr_v3(fabsf(v.x) == 1.0f ? v.x : 0.0f, fabsf(v.y) == 1.0f ? v.y : 0.0f,
                                 fabsf(v.z) == 1.0f ? v.z : 0.0f);
            assert_vec_near(n[i], want, 1e-6f);
        } else if (on == 2) {
            /* An edge vertex (not a corner) touches two quads of each of
             * its faces, as the corner with both triangles of one and with
             * one triangle of the other: three equal triangles per face,
             * so the normal is the exact diagonal of the two faces. */
            float h = 1.0f / sqrtf(2.0f);
            gr_vec3 want = gr_v3(fabsf(v.x) == 1.0f ? v.x * h : 0.0f, fabsf(v.y) == 1.0f ? v.y * h : 0.0f,
                                 fabsf(v.z) == 1.0f ? v.z * h : 0.0f);
            assert_vec_near(n[i], want, 1e-6f);
        }
    }
    /* Area weighting: a vertex shared by a triangle of area 3 facing +z and
     * one of area 1 facing +x gets (1, 0, 3) / sqrt 10. */
    {
        gr_vec3 v[5] = {{0.0f, 0.0f, 0.0f}, {3.0f, 0.0f, 0.0f}, {0.0f, 2.0f, 0.0f},
                        {0.0f, 0.0f, -1.0f}, {0.0f, 2.0f, 0.0f}};
        uint32_t idx[6] = {0, 1, 2, 0, 3, 4};
        m.verts = v;
        m.idx = idx;
        m.n_verts = 5;
        m.n_tris = 2;
        gr_mesh_vertex_normals(&m, n);
        assert_vec_near(n[0], gr_v3(1.0f / sqrtf(10.0f), 0.0f, 3.0f / sqrtf(10.0f)), 1e-6f);
        assert_vec_near(n[1], gr_v3(0.0f, 0.0f, 1.0f), 1e-6f);
        assert_vec_near(n[3], gr_v3(1.0f, 0.0f, 0.0f), 1e-6f);
    }
    /* Tiny triangles (the squared cross product underflows) still get a
     * unit normal; a degenerate one contributes nothing. */
    {
        gr_vec3 v[6] = {{0.0f, 0.0f, 0.0f}, {1e-20f, 0.0f, 0.0f}, {0.0f, 1e-20f, 0.0f},
                        {1.0f, 1.0f, 1.0f}, {2.0f, 2.0f, 2.0f}, {3.0f, 3.0f, 3.0f}};
        uint32_t idx[6] = {0, 1, 2, 3, 4, 5};
        m.verts = v;
        m.idx = idx;
        m.n_verts = 6;
        m.n_tris = 2;
        gr_mesh_vertex_normals(&m, n);
        assert_vec_near(n[0], gr_v3(0.0f, 0.0f, 1.0f), 1e-6f);
        assert_vec_near(n[4], gr_v3(0.0f, 1.0f, 0.0f), 0.0f);
    }
}

/* ---- validation ---------------------------------------------------------------- */

static void test_validate(void **state)
{
    static gr_vec3 v[4096];
    static uint32_t idx[3 * 13];
    gr_mesh m;
    gr_error err;
    uint32_t i;
    (void)state;
    for (i = 0; i < 4096; i++) {
        v[i] = gr_v3((float)i, (float)(i % 7), -(float)(i % 13));
    }
    for (i = 0; i < 3 * 13; i++) {
        idx[i] = i;
    }
    m.verts = v;
    m.idx = idx;
    m.n_verts = 4096;
    m.n_tris = 13;
    assert_int_equal(gr_mesh_validate(&m, &err), GR_OK);
    assert_int_equal(err.code, GR_OK);
    assert_string_equal(err.msg, "");
    assert_int_equal(gr_mesh_validate(&m, NULL), GR_OK);

    idx[3 * 12 + 1] = 9001;
    assert_int_equal(gr_mesh_validate(&m, &err), GR_EINVAL);
    assert_int_equal(err.code, GR_EINVAL);
    assert_string_equal(err.msg, "triangle 12: vertex index 9001 out of range (mesh has 4096 vertices)");
    assert_int_equal(gr_mesh_validate(&m, NULL), GR_EINVAL);
    /* The first bad triangle is named; n_verts itself is out of range. */
    idx[3 * 5] = 4096;
    assert_int_equal(gr_mesh_validate(&m, &err), GR_EINVAL);
    assert_string_equal(err.msg, "triangle 5: vertex index 4096 out of range (mesh has 4096 vertices)");
    /* The loops skip bad triangles instead of reading out of bounds. */
    {
        gr_ray r = gr_test_ray(gr_v3(0.0f, 0.0f, 5.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, INFINITY);
        gr_hit h;
        gr_vec3 nrm[4096];
        (void)gr_mesh_intersect(&m, &r, &h);
        (void)gr_mesh_occluded(&m, &r);
        gr_mesh_vertex_normals(&m, nrm);
    }
    idx[3 * 5] = 15;
    idx[3 * 12 + 1] = 37;

    v[7].y = NAN;
    assert_int_equal(gr_mesh_validate(&m, &err), GR_EINVAL);
    assert_string_equal(err.msg, "vertex 7: coordinate is not finite");
    v[7].y = 0.0f;
    v[4000].z = -INFINITY;
    assert_int_equal(gr_mesh_validate(&m, &err), GR_EINVAL);
    assert_string_equal(err.msg, "vertex 4000: coordinate is not finite");
    v[4000].z = 0.0f;
    assert_int_equal(gr_mesh_validate(&m, &err), GR_OK);

    assert_int_equal(gr_mesh_validate(NULL, &err), GR_EINVAL);
    assert_string_equal(err.msg, "mesh is NULL");
    m.verts = NULL;
    assert_int_equal(gr_mesh_validate(&m, &err), GR_EINVAL);
    assert_string_equal(err.msg, "mesh has 4096 vertices but no vertex array");
    m.verts = v;
    m.idx = NULL;
    assert_int_equal(gr_mesh_validate(&m, &err), GR_EINVAL);
    assert_string_equal(err.msg, "mesh has 13 triangles but no index array");
    /* A mesh with no triangles may have no index array. */
    m.n_tris = 0;
    assert_int_equal(gr_mesh_validate(&m, &err), GR_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hit_exact),
        cmocka_unit_test(test_miss),
        cmocka_unit_test(test_double_sided),
        cmocka_unit_test(test_tmin_tmax_inclusive),
        cmocka_unit_test(test_degenerate_triangles),
        cmocka_unit_test(test_bad_rays),
        cmocka_unit_test(test_against_reference),
        cmocka_unit_test(test_empty_and_null),
        cmocka_unit_test(test_closest_anyhit_agree),
        cmocka_unit_test(test_ties_lower_index),
        cmocka_unit_test(test_watertight_cube),
        cmocka_unit_test(test_watertight_icosphere),
        cmocka_unit_test(test_vertex_normals),
        cmocka_unit_test(test_validate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
