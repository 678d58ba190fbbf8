/*
 * test_cave.c - the built-in Blue-Grotto-like cave.
 *
 * Sizes and bytes (counts as built, pinned counts, a pinned checksum of the
 * vertex and index bits, which must be the same on every platform), the
 * mesh is valid and inside its documented box, and the shape does what the
 * renderer relies on: the chamber is closed except for the two openings
 * (rays from inside either hit rock or leave through a hole), the openings
 * are clear, the rock band between them blocks, light from outside reaches
 * deep inside through the entrance, vertex normals point out of the rock
 * into open space, the slab's inner face is exactly the tube's mouth (no
 * vertex of it in the rock beside the tube, every triangle facing the
 * chamber, sharing the mouth ring), and the surface is closed: every edge
 * off the outer outline is met by one other, running the other way.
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
#include "gr_test.h"

/* Pinned: change them only with the cave, and say so in docs/cave.md. */
#define CAVE_VERTS 869u
#define CAVE_TRIS 1492u
#define CAVE_CHECKSUM 0x2fc383ac4bf8eff0ULL

/* The openings, as documented: x0, x1, y0, y1 in the slab 0 <= z <= 2.5. */
static const float upper_hole[4] = {-1.0f, 1.0f, -0.3f, 1.0f};
static const float lower_hole[4] = {-2.25f, 2.25f, -6.3f, -1.8f};
/* The inner face's grid round both openings; beyond it, out to the tube's
 * mouth ring, the zipper. */
static const float inner_rect[4] = {-3.5f, 3.5f, -7.5f, 2.0f};

typedef struct cave {
    gr_vec3 *v;
    uint32_t *idx;
    gr_vec3 *n;
    gr_mesh m;
} cave;

static int setup(void **state)
{
    cave *c = calloc(1, sizeof *c);
    uint32_t nv, nt;
    gr_cave_builtin_counts(&nv, &nt);
    c->v = calloc(nv, sizeof *c->v);
    c->idx = calloc(3 * (size_t)nt, sizeof *c->idx);
    c->n = calloc(nv, sizeof *c->n);
    gr_cave_builtin_build(c->v, c->idx, &c->m);
    gr_mesh_vertex_normals(&c->m, c->n);
    *state = c;
    return 0;
}

static int teardown(void **state)
{
    cave *c = *state;
    free(c->v);
    free(c->idx);
    free(c->n);
    free(c);
    return 0;
}

static uint64_t cave_checksum(const cave *c)
{
    uint64_t h = 0xcbf29ce484222325ULL;
    uint32_t i;
    for (i = 0; i < c->m.n_verts; i++) {
        float f[3];
        uint32_t w[3];
        f[0] = c->v[i].x;
        f[1] = c->v[i].y;
        f[2] = c->v[i].z;
        memcpy(w, f, sizeof w);
        h = gr_test_fnv_word(gr_test_fnv_word(gr_test_fnv_word(h, w[0]), w[1]), w[2]);
    }
    for (i = 0; i < 3 * c->m.n_tris; i++) {
        h = gr_test_fnv_word(h, c->idx[i]);
    }
    return h;
}

/* ---- sizes and bytes ------------------------------------------------------ */

static void test_counts(void **state)
{
    cave *c = *state;
    uint32_t nv = 0, nt = 0, i;
    gr_vec3 *v;
    uint32_t *idx;
    gr_mesh m;
    gr_cave_builtin_counts(&nv, &nt);
    assert_int_equal(nv, CAVE_VERTS);
    assert_int_equal(nt, CAVE_TRIS);
    assert_int_equal(c->m.n_verts, nv);
    assert_int_equal(c->m.n_tris, nt);
    assert_ptr_equal(c->m.verts, c->v);
    assert_ptr_equal(c->m.idx, c->idx);
    /* Build writes exactly that much: guard cells past the end stay. */
    v = malloc((nv + 4) * sizeof *v);
    idx = malloc((3 * (size_t)nt + 4) * sizeof *idx);
    for (i = 0; i < 4; i++) {
        v[nv + i] = gr_v3(123.0f, 456.0f, 789.0f);
        idx[3 * nt + i] = 0xdeadbeefu;
    }
    gr_cave_builtin_build(v, idx, &m);
    for (i = 0; i < 4; i++) {
        assert_true(v[nv + i].x == 123.0f && v[nv + i].y == 456.0f && v[nv + i].z == 789.0f);
        assert_int_equal(idx[3 * nt + i], 0xdeadbeefu);
    }
    /* Either count pointer may be NULL. */
    gr_cave_builtin_counts(NULL, &nt);
    gr_cave_builtin_counts(&nv, NULL);
    assert_int_equal(nv, CAVE_VERTS);
    assert_int_equal(nt, CAVE_TRIS);
    /* Every vertex is used by some triangle. */
    {
        unsigned char *used = calloc(nv, 1);
        for (i = 0; i < 3 * nt; i++) {
            used[idx[i]] = 1;
        }
        for (i = 0; i < nv; i++) {
            if (!used[i]) {
                fail_msg("vertex %u is on no triangle", (unsigned)i);
            }
        }
        free(used);
    }
    free(v);
    free(idx);
}

static void test_valid_and_bounded(void **state)
{
    cave *c = *state;
    gr_error err;
    uint32_t i;
    assert_int_equal(gr_mesh_validate(&c->m, &err), GR_OK);
    for (i = 0; i < c->m.n_verts; i++) {
        gr_vec3 p = c->v[i];
        assert_true(isfinite(p.x) && isfinite(p.y) && isfinite(p.z));
        assert_true(p.x >= -60.0f && p.x <= 60.0f);
        assert_true(p.y >= -42.0f && p.y <= 25.0f);
        assert_true(p.z >= -70.0f && p.z <= 2.5f);
        /* Below the cliff top, everything but the cliff (z = 2.5, receding
         * by at most 0.4 m) and the tunnels lies at z <= 0 (the tube ends
         * in the inner face). */
        if (p.z > 0.0f && p.y < 25.0f) {
            assert_true(p.z >= 2.1f || (fabsf(p.x) <= 2.25f && p.y >= -6.3f && p.y <= 1.0f));
        }
    }
    /* No degenerate triangles. */
    for (i = 0; i < c->m.n_tris; i++) {
        gr_vec3 a = c->v[c->idx[3 * i]], b = c->v[c->idx[3 * i + 1]], d = c->v[c->idx[3 * i + 2]];
        gr_vec3 n = gr_v3_cross(gr_v3_sub(b, a), gr_v3_sub(d, a));
        assert_true(gr_v3_dot(n, n) > 1e-6f);
    }
}

static void test_deterministic(void **state)
{
    cave *c = *state;
    uint32_t nv = c->m.n_verts, nt = c->m.n_tris;
    gr_vec3 *v = malloc(nv * sizeof *v);
    uint32_t *idx = malloc(3 * (size_t)nt * sizeof *idx);
    gr_mesh m;
    uint64_t sum;
    memset(v, 0xa5, nv * sizeof *v);
    gr_cave_builtin_build(v, idx, &m);
    assert_memory_equal(v, c->v, nv * sizeof *v);
    assert_memory_equal(idx, c->idx, 3 * (size_t)nt * sizeof *idx);
    free(v);
    free(idx);
    sum = cave_checksum(c);
    if (sum != CAVE_CHECKSUM) {
        fail_msg("cave checksum 0x%016llx, pinned 0x%016llx", (unsigned long long)sum,
                 (unsigned long long)CAVE_CHECKSUM);
    }
}

/* ---- the shape ---------------------------------------------------------------- */

static int in_rect(const float *r, float x, float y, float tol)
{
    return x >= r[0] - tol && x <= r[1] + tol && y >= r[2] - tol && y <= r[3] + tol;
}

/* A ray that hits nothing must have left through an opening: it crosses
 * both faces of the slab inside the same hole. */
static void assert_escape_through_hole(gr_ray r)
{
    float t0, t1;
    gr_vec3 p0, p1;
    if (!(r.dir.z > 0.0f)) {
        fail_msg("ray (%g %g %g) -> (%g %g %g) escapes away from the entrance", (double)r.org.x,
                 (double)r.org.y, (double)r.org.z, (double)r.dir.x, (double)r.dir.y,
                 (double)r.dir.z);
    }
    t0 = (0.0f - r.org.z) / r.dir.z;
    t1 = (2.5f - r.org.z) / r.dir.z;
    p0 = gr_v3_madd(r.org, r.dir, t0);
    p1 = gr_v3_madd(r.org, r.dir, t1);
    if (!((in_rect(upper_hole, p0.x, p0.y, 1e-3f) && in_rect(upper_hole, p1.x, p1.y, 1e-3f))
          || (in_rect(lower_hole, p0.x, p0.y, 1e-3f) && in_rect(lower_hole, p1.x, p1.y, 1e-3f)))) {
        fail_msg("ray (%g %g %g) -> (%g %g %g) escapes at z=0 (%g, %g), z=2.5 (%g, %g)",
                 (double)r.org.x, (double)r.org.y, (double)r.org.z, (double)r.dir.x,
                 (double)r.dir.y, (double)r.dir.z, (double)p0.x, (double)p0.y, (double)p1.x,
                 (double)p1.y);
    }
}

/* n random directions from o: each hits rock or escapes through a hole.
 * Returns how many escaped. */
static int shoot_from(const cave *c, gr_vec3 o, int n)
{
    int i, escaped = 0;
    for (i = 0; i < n; i++) {
        gr_ray r = gr_test_ray(o, gr_test_rnd_dir(), 0.0f, INFINITY);
        gr_hit h;
        int hit = gr_mesh_intersect(&c->m, &r, &h);
        assert_int_equal(gr_mesh_occluded(&c->m, &r), hit);
        if (!hit) {
            assert_escape_through_hole(r);
            escaped++;
        }
    }
    return escaped;
}

static void test_closed_from_camera(void **state)
{
    cave *c = *state;
    gr_test_seed(1u);
    /* The default camera; a few rays of 20k leave through the holes
     * (their solid angle from 22 m is about 0.005 + 0.04 sr). */
    assert_true(shoot_from(c, gr_v3(0.0f, 1.5f, -22.0f), 20000) < 200);
    gr_test_seed(2u);
    shoot_from(c, gr_v3(0.0f, 3.0f, -30.0f), 10000);
    /* Points all over the chamber, above and below the water. */
    {
        static const float pts[][3] = {{0.0f, 3.0f, -30.0f}, {0.0f, 10.0f, -25.0f},
                                       {5.0f, 0.5f, -40.0f}, {-4.0f, -10.0f, -12.0f},
                                       {0.0f, -30.0f, -50.0f}, {2.0f, 4.0f, -2.0f},
                                       {0.0f, 0.4f, -0.5f}, {0.0f, -4.0f, -0.5f}};
        size_t k;
        for (k = 0; k < sizeof pts / sizeof pts[0]; k++) {
            gr_test_seed(100u + k);
            shoot_from(c, gr_v3(pts[k][0], pts[k][1], pts[k][2]), 5000);
        }
    }
}

static void test_openings_clear(void **state)
{
    cave *c = *state;
    gr_vec3 cam = gr_v3(0.0f, 1.5f, -22.0f);
    int i, j;
    gr_ray r;
    gr_hit h;
    /* From the camera to the upper hole's centre: nothing before z = 2.5
     * (and nothing after: open sea). */
    r = gr_test_ray(cam, gr_v3_sub(gr_v3(0.0f, 0.4f, 1.25f), cam), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 0);
    /* A bundle across the upper hole, kept 5 cm off its rim. */
    for (j = 0; j <= 8; j++) {
        for (i = 0; i <= 8; i++) {
            gr_vec3 p = gr_v3(-0.95f + 1.9f * (float)i / 8.0f, -0.25f + 1.2f * (float)j / 8.0f, 1.25f);
            gr_vec3 d = gr_v3_sub(p, cam);
            /* Only rays that stay inside the hole all through the slab. */
            gr_vec3 p0 = gr_v3_madd(cam, d, (0.0f - cam.z) / d.z);
            gr_vec3 p1 = gr_v3_madd(cam, d, (2.5f - cam.z) / d.z);
            if (!in_rect(upper_hole, p0.x, p0.y, -1e-3f) || !in_rect(upper_hole, p1.x, p1.y, -1e-3f)) {
                continue;
            }
            r = gr_test_ray(cam, d, 0.0f, (2.5f - cam.z) / d.z);
            assert_int_equal(gr_mesh_occluded(&c->m, &r), 0);
        }
    }
    /* Through the submerged opening from inside. */
    r = gr_test_ray(gr_v3(0.0f, -4.0f, -10.0f), gr_v3(0.0f, 0.0f, 15.0f), 0.0f, 1.0f);
    assert_int_equal(gr_mesh_occluded(&c->m, &r), 0);
    for (j = 0; j <= 6; j++) {
        for (i = 0; i <= 6; i++) {
            gr_vec3 o = gr_v3(-2.2f + 4.4f * (float)i / 6.0f, -6.25f + 4.4f * (float)j / 6.0f, -10.0f);
            r = gr_test_ray(o, gr_v3(0.0f, 0.0f, 1.0f), 0.0f, 15.0f);
            assert_int_equal(gr_mesh_occluded(&c->m, &r), 0);
        }
    }
    /* The rock band between the openings blocks: a ray from inside toward
     * (0, -1, 5) enters the submerged tunnel and meets its lintel; a level
     * ray at y = -1 meets the slab's inner face at z = 0. */
    r = gr_test_ray(gr_v3(0.0f, -4.0f, -10.0f), gr_v3(0.0f, 3.0f, 15.0f), 0.0f, 1.0f);
    assert_int_equal(gr_mesh_occluded(&c->m, &r), 1);
    assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
    {
        gr_vec3 p = gr_v3_madd(r.org, r.dir, h.t);
        assert_true(fabsf(p.y - (-1.8f)) < 1e-4f && p.z > 0.0f && p.z < 2.5f);
    }
    r = gr_test_ray(gr_v3(0.0f, -1.0f, -10.0f), gr_v3(0.0f, 0.0f, 1.0f), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
    assert_true(fabsf(h.t - 10.0f) < 1e-5f);
    /* Just above and below the band, the openings. */
    r = gr_test_ray(gr_v3(0.0f, -0.2f, -10.0f), gr_v3(0.0f, 0.0f, 1.0f), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_occluded(&c->m, &r), 0);
    r = gr_test_ray(gr_v3(0.0f, -1.9f, -10.0f), gr_v3(0.0f, 0.0f, 1.0f), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_occluded(&c->m, &r), 0);
    /* Beside the upper hole: rock. */
    r = gr_test_ray(gr_v3(1.1f, 0.4f, -10.0f), gr_v3(0.0f, 0.0f, 1.0f), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_occluded(&c->m, &r), 1);
}

static void test_from_outside(void **state)
{
    cave *c = *state;
    gr_ray r;
    gr_hit h;
    gr_vec3 p;
    /* Through the entrance, deep into the chamber: the back wall. */
    r = gr_test_ray(gr_v3(0.0f, 0.4f, 10.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
    p = gr_v3_madd(r.org, r.dir, h.t);
    assert_true(p.z < -50.0f);
    /* Through the submerged opening likewise. */
    r = gr_test_ray(gr_v3(0.0f, -4.0f, 10.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
    assert_true(r.org.z - h.t < -50.0f);
    /* Everywhere else the cliff, at z = 2.5 less its relief of at most
     * 0.4 m, facing the sea. */
    r = gr_test_ray(gr_v3(10.0f, 3.0f, 30.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
    assert_true(h.t >= 27.5f - 1e-5f && h.t <= 27.9f + 1e-5f);
    assert_true(c->n[c->idx[3 * h.prim]].z > 0.95f);
    /* Round the entrance the cliff is flat: the tunnels meet it there. */
    r = gr_test_ray(gr_v3(1.5f, 0.5f, 30.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
    assert_true(fabsf(h.t - 27.5f) < 1e-5f);
    r = gr_test_ray(gr_v3(0.0f, 3.0f, 30.0f), gr_v3(0.0f, -0.1f, -1.0f), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_occluded(&c->m, &r), 1);
    /* From the sky: the cliff top at y = 25, above the chamber too. */
    r = gr_test_ray(gr_v3(3.0f, 100.0f, -30.0f), gr_v3(0.0f, -1.0f, 0.0f), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
    assert_true(fabsf(h.t - 75.0f) < 1e-5f);
    /* Beyond the cliff's sides and top, open sky. */
    r = gr_test_ray(gr_v3(0.0f, 3.0f, 30.0f), gr_v3(0.0f, 1.0f, 0.0f), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_occluded(&c->m, &r), 0);
    r = gr_test_ray(gr_v3(0.0f, 26.0f, 30.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_occluded(&c->m, &r), 0);
}

/* The chamber's size along its length, measured by rays from its axis. */
static void test_dimensions(void **state)
{
    cave *c = *state;
    float zs[] = {-3.0f, -28.0f, -52.0f};
    float wmin[] = {13.0f, 23.0f, 10.0f}, wmax[] = {17.5f, 29.0f, 16.0f};
    float hmin[] = {5.0f, 11.5f, 6.0f}, hmax[] = {7.5f, 14.5f, 9.5f};
    size_t k;
    for (k = 0; k < 3; k++) {
        gr_vec3 o = gr_v3(0.0f, 1.0f, zs[k]);
        gr_ray r;
        gr_hit h;
        float left, right, up;
        r = gr_test_ray(o, gr_v3(-1.0f, 0.0f, 0.0f), 0.0f, INFINITY);
        assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
        left = h.t;
        r.dir = gr_v3(1.0f, 0.0f, 0.0f);
        assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
        right = h.t;
        r.dir = gr_v3(0.0f, 1.0f, 0.0f);
        assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
        up = h.t + 1.0f;
        if (left + right < wmin[k] || left + right > wmax[k] || up < hmin[k] || up > hmax[k]) {
            fail_msg("at z = %g: width %g, roof %g", (double)zs[k], (double)(left + right), (double)up);
        }
        /* The walls reach down: 30 m below the water, still walls. */
        r.org = gr_v3(0.0f, -30.0f, zs[k]);
        r.dir = gr_v3(1.0f, 0.0f, 0.0f);
        assert_int_equal(gr_mesh_occluded(&c->m, &r), 1);
        r.dir = gr_v3(-1.0f, 0.0f, 0.0f);
        assert_int_equal(gr_mesh_occluded(&c->m, &r), 1);
    }
    /* Length: from the entrance's inner face to the back wall, along the
     * axis at the water line. */
    {
        gr_ray r = gr_test_ray(gr_v3(0.0f, 0.5f, -1.0f), gr_v3(0.0f, 0.0f, -1.0f), 0.0f, INFINITY);
        gr_hit h;
        assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
        assert_true(h.t + 1.0f > 54.0f && h.t + 1.0f < 60.0f);
    }
}

static void test_normals_face_open_space(void **state)
{
    cave *c = *state;
    uint32_t i, n_tube = 0;
    for (i = 0; i < c->m.n_verts; i++) {
        gr_vec3 p = c->v[i], n = c->n[i];
        assert_true(fabsf(sqrtf(gr_v3_dot(n, n)) - 1.0f) < 1e-5f);
        /* The tube's vertices (the cliff's are at z >= 2.1, the cap's
         * centre is behind z = -57, the cliff top at y = 25, the inner
         * face's own vertices in the rectangle round the openings; the
         * mouth ring at z = 0 is the tube's): the normal points toward a
         * point inside, below the axis. */
        if (p.z <= 0.0f && p.z > -57.0f && p.y < 25.0f && !(p.z == 0.0f && in_rect(inner_rect, p.x, p.y, 0.0f))) {
            gr_vec3 inside = gr_v3(0.0f, -14.0f, p.z);
            n_tube++;
            if (gr_v3_dot(n, gr_v3_sub(p, inside)) >= 0.0f) {
                fail_msg("vertex %u (%g %g %g): normal (%g %g %g) points into the rock", (unsigned)i,
                         (double)p.x, (double)p.y, (double)p.z, (double)n.x, (double)n.y, (double)n.z);
            }
        }
    }
    assert_int_equal(n_tube, 24u * 20u);
    /* The flat parts: exact axis normals. */
    for (i = 0; i < c->m.n_tris; i++) {
        uint32_t k;
        for (k = 0; k < 3; k++) {
            gr_vec3 n = c->n[c->idx[3 * i + k]];
            int all_out = 1, all_in = 1, all_top = 1;
            uint32_t j;
            for (j = 0; j < 3; j++) {
                gr_vec3 q = c->v[c->idx[3 * i + j]];
                all_out &= q.z == 2.5f;
                all_in &= q.z == 0.0f;
                all_top &= q.y == 25.0f;
            }
            if (all_out) {
                /* The flat cliff round the openings: its outer vertices
                 * also touch the relief, which tilts them a little. */
                assert_true(n.z > 0.95f);
            } else if (all_in) {
                /* The mouth ring's vertices are the tube's too: their
                 * normals lean into the chamber. */
                gr_vec3 q = c->v[c->idx[3 * i + k]];
                if (in_rect(inner_rect, q.x, q.y, 0.0f)) {
                    assert_true(n.z == -1.0f);
                } else {
                    assert_true(n.z < -0.1f);
                }
            } else if (all_top) {
                assert_true(n.y == 1.0f);
            }
        }
    }
    /* Tunnel walls face into their tunnels: the submerged tunnel's floor
     * faces up, its lintel down, its sides toward x = 0. */
    {
        gr_ray r;
        gr_hit h;
        const uint32_t *t;
        r = gr_test_ray(gr_v3(0.0f, -4.0f, 1.25f), gr_v3(0.0f, -1.0f, 0.0f), 0.0f, INFINITY);
        assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
        assert_true(fabsf(h.t - 2.3f) < 1e-5f);
        t = c->idx + 3 * h.prim;
        assert_true(c->n[t[0]].y == 1.0f && c->n[t[1]].y == 1.0f && c->n[t[2]].y == 1.0f);
        r.dir = gr_v3(0.0f, 1.0f, 0.0f);
        assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
        t = c->idx + 3 * h.prim;
        assert_true(c->n[t[0]].y == -1.0f);
        r.dir = gr_v3(1.0f, 0.0f, 0.0f);
        assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
        t = c->idx + 3 * h.prim;
        assert_true(c->n[t[0]].x == -1.0f);
        r.dir = gr_v3(-1.0f, 0.0f, 0.0f);
        assert_int_equal(gr_mesh_intersect(&c->m, &r, &h), 1);
        t = c->idx + 3 * h.prim;
        assert_true(c->n[t[0]].x == 1.0f);
    }
    /* Geometric normals agree with the shading side: every triangle hit
     * from inside the chamber is seen from its front. */
    {
        int i2;
        gr_test_seed(3u);
        for (i2 = 0; i2 < 5000; i2++) {
            gr_ray r = gr_test_ray(gr_v3(0.0f, 2.0f, -25.0f), gr_test_rnd_dir(), 0.0f, INFINITY);
            gr_hit h;
            if (gr_mesh_intersect(&c->m, &r, &h)) {
                const uint32_t *t = c->idx + 3 * h.prim;
                gr_vec3 a = c->v[t[0]], b = c->v[t[1]], d = c->v[t[2]];
                gr_vec3 gn = gr_v3_cross(gr_v3_sub(b, a), gr_v3_sub(d, a));
                assert_true(gr_v3_dot(gn, r.dir) < 0.0f);
            }
        }
        /* And from the sea outside. */
        for (i2 = 0; i2 < 5000; i2++) {
            gr_vec3 d = gr_test_rnd_dir();
            gr_ray r = gr_test_ray(gr_v3(0.0f, 3.0f, 30.0f), d, 0.0f, INFINITY);
            gr_hit h;
            if (d.z < 0.0f && gr_mesh_intersect(&c->m, &r, &h)) {
                const uint32_t *t = c->idx + 3 * h.prim;
                gr_vec3 a = c->v[t[0]], b = c->v[t[1]], e = c->v[t[2]];
                gr_vec3 gn = gr_v3_cross(gr_v3_sub(b, a), gr_v3_sub(e, a));
                assert_true(gr_v3_dot(gn, r.dir) < 0.0f);
            }
        }
    }
}

/* Is triangle t all in the inner face's plane z = 0? (The tunnels also
 * reach z = 2.5, the tube z < 0.) */
static int inner_face_tri(const cave *c, uint32_t t)
{
    uint32_t k;
    for (k = 0; k < 3; k++) {
        if (c->v[c->idx[3 * t + k]].z != 0.0f) {
            return 0;
        }
    }
    return 1;
}

/* The inner face ends at the tube's mouth ring: it faces the chamber
 * everywhere (no flipped or folded zipper triangle), none of its vertices
 * lies outside the ring (in the rock beside the tube, where sky rays would
 * escape and light the face with a halo), it shares the ring's vertices
 * with the tube, and its area is the ring's less the openings' (so its
 * triangles do not overlap). */
static void test_inner_face_ends_at_mouth(void **state)
{
    cave *c = *state;
    uint32_t i, k, n_edges = 0, n_face = 0;
    uint32_t *ea = calloc(3 * (size_t)c->m.n_tris, sizeof *ea);
    uint32_t *eb = calloc(3 * (size_t)c->m.n_tris, sizeof *eb);
    unsigned char *on_face = calloc(c->m.n_verts, 1);
    double ring_area = 0.0, face_area = 0.0;
    /* The mouth ring's edges: edges in z = 0 of tube triangles (those
     * reaching z < 0), directed as the tube winds them. */
    for (i = 0; i < c->m.n_tris; i++) {
        const uint32_t *t = c->idx + 3 * i;
        int tube = 0;
        for (k = 0; k < 3; k++) {
            tube |= c->v[t[k]].z < 0.0f;
        }
        for (k = 0; tube && k < 3; k++) {
            uint32_t a = t[k], b = t[(k + 1) % 3];
            if (c->v[a].z == 0.0f && c->v[b].z == 0.0f) {
                ea[n_edges] = a;
                eb[n_edges] = b;
                n_edges++;
                ring_area += 0.5 * (((double)c->v[a].x * (double)c->v[b].y) - ((double)c->v[b].x * (double)c->v[a].y));
            }
        }
    }
    assert_int_equal(n_edges, 20u);
    ring_area = fabs(ring_area);
    for (i = 0; i < c->m.n_tris; i++) {
        const uint32_t *t = c->idx + 3 * i;
        gr_vec3 gn;
        if (!inner_face_tri(c, i)) {
            continue;
        }
        n_face++;
        gn = gr_v3_cross(gr_v3_sub(c->v[t[1]], c->v[t[0]]), gr_v3_sub(c->v[t[2]], c->v[t[0]]));
        if (!(gn.z < -1e-3f)) {
            fail_msg("inner-face triangle %u does not face -z (2 area %g)", (unsigned)i, (double)gn.z);
        }
        face_area += -0.5 * (double)gn.z;
        for (k = 0; k < 3; k++) {
            gr_vec3 p = c->v[t[k]];
            float xmin = INFINITY, xmax = -INFINITY;
            uint32_t e;
            on_face[t[k]] = 1;
            /* The ring's x-extent at this height. */
            for (e = 0; e < n_edges; e++) {
                gr_vec3 a = c->v[ea[e]], b = c->v[eb[e]];
                if (p.y < fminf(a.y, b.y) || p.y > fmaxf(a.y, b.y)) {
                    continue;
                }
                if (a.y == b.y) {
                    xmin = fminf(xmin, fminf(a.x, b.x));
                    xmax = fmaxf(xmax, fmaxf(a.x, b.x));
                } else {
                    float x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
                    xmin = fminf(xmin, x);
                    xmax = fmaxf(xmax, x);
                }
            }
            if (!(p.x >= xmin - 1e-4f && p.x <= xmax + 1e-4f)) {
                fail_msg("inner-face vertex %u (%g %g) outside the mouth ring [%g, %g]",
                         (unsigned)t[k], (double)p.x, (double)p.y, (double)xmin, (double)xmax);
            }
        }
    }
    /* Grid 21 cells, zipper 20 + 20. */
    assert_int_equal(n_face, 82u);
    /* Every ring vertex is the inner face's too (no crack, no copy). */
    for (i = 0; i < n_edges; i++) {
        assert_true(on_face[ea[i]] && on_face[eb[i]]);
    }
    {
        double holes = (2.0 * 1.3) + (4.5 * 4.5);
        if (fabs(face_area - (ring_area - holes)) > 1e-4 * ring_area) {
            fail_msg("inner face %g m^2, mouth ring %g less the openings %g", face_area, ring_area,
                     holes);
        }
    }
    free(ea);
    free(eb);
    free(on_face);
}

static int same_point(gr_vec3 a, gr_vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

/* Is the edge a - b on the mesh's open outline: the cliff's sides and
 * foot, the cliff top's sides and back? */
static int on_outline(gr_vec3 a, gr_vec3 b)
{
    /* The massif is closed on its sides, back and top: the only open
     * edges are its foot, y = -40 (below any sea floor), round the cliff,
     * the side walls and the back wall. */
    return a.y == -40.0f && b.y == -40.0f && (a.z >= 2.1f || b.z >= 2.1f || fabsf(a.x) == 60.0f ||
                                              a.z == -70.0f);
}

/* No cracks and no T-junctions anywhere: every edge off the outline is
 * met, by position, by exactly one other edge, running the other way (the
 * two triangles agree on which side is open space); outline edges by
 * none. */
static void test_closed_surface(void **state)
{
    cave *c = *state;
    uint32_t ne = 3 * c->m.n_tris, e, f;
    for (e = 0; e < ne; e++) {
        uint32_t t = e / 3, k = e % 3;
        gr_vec3 a = c->v[c->idx[3 * t + k]], b = c->v[c->idx[3 * t + (k + 1) % 3]];
        int same = 0, opposite = 0;
        for (f = 0; f < ne; f++) {
            uint32_t t2 = f / 3, k2 = f % 3;
            gr_vec3 a2 = c->v[c->idx[3 * t2 + k2]], b2 = c->v[c->idx[3 * t2 + (k2 + 1) % 3]];
            same += same_point(a, a2) && same_point(b, b2);
            opposite += same_point(a, b2) && same_point(b, a2);
        }
        if (same != 1 || opposite != (on_outline(a, b) ? 0 : 1)) {
            fail_msg("edge (%g %g %g) - (%g %g %g) of triangle %u: %d alike, %d opposite",
                     (double)a.x, (double)a.y, (double)a.z, (double)b.x, (double)b.y, (double)b.z,
                     (unsigned)t, same, opposite);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_counts),
        cmocka_unit_test(test_valid_and_bounded),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_closed_from_camera),
        cmocka_unit_test(test_openings_clear),
        cmocka_unit_test(test_from_outside),
        cmocka_unit_test(test_dimensions),
        cmocka_unit_test(test_normals_face_open_space),
        cmocka_unit_test(test_inner_face_ends_at_mouth),
        cmocka_unit_test(test_closed_surface),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
