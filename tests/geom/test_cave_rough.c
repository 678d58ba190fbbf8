/*
 * test_cave_rough.c - the rough-rock benchmark cave (geom/cave_rough.c).
 *
 * Sizes (pinned), a valid mesh inside its box with no degenerate
 * triangle, the same bytes on every build (built twice, and a pinned
 * checksum), the slab's inner face a fold-free zipper that ends exactly at
 * the mouth ring, the chamber closed except for the two openings (a few
 * thousand random rays from points inside either hit rock or leave
 * through a hole; the exhaustive loop, about 1 s), and the surface closed:
 * every edge off the outer outline met by exactly one other, running the
 * other way (no crack, no T-junction).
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

/* Pinned: change them only with the cave, and say so in docs/bench.md. */
#define ROUGH_VERTS 74576u
#define ROUGH_TRIS 147584u
#define ROUGH_CHECKSUM 0xc07df9df4efb4f45ULL

static const float upper_hole[4] = {-1.0f, 1.0f, -0.3f, 1.0f};
static const float lower_hole[4] = {-2.25f, 2.25f, -6.3f, -1.8f};

typedef struct cave {
    gr_vec3 *v;
    uint32_t *idx;
    gr_mesh m;
} cave;

static int setup(void **state)
{
    cave *c = calloc(1, sizeof *c);
    uint32_t nv, nt;
    gr_cave_rough_counts(&nv, &nt);
    c->v = calloc(nv, sizeof *c->v);
    c->idx = calloc(3 * (size_t)nt, sizeof *c->idx);
    gr_cave_rough_build(c->v, c->idx, &c->m);
    *state = c;
    return 0;
}

static int teardown(void **state)
{
    cave *c = *state;
    free(c->v);
    free(c->idx);
    free(c);
    return 0;
}

static uint64_t checksum(const gr_mesh *m)
{
    uint64_t h = 0xcbf29ce484222325ULL;
    uint32_t i;
    for (i = 0; i < m->n_verts; i++) {
        uint32_t w[3];
        memcpy(w, &m->verts[i], sizeof w);
        h = gr_test_fnv_word(gr_test_fnv_word(gr_test_fnv_word(h, w[0]), w[1]), w[2]);
    }
    for (i = 0; i < 3 * m->n_tris; i++) {
        h = gr_test_fnv_word(h, m->idx[i]);
    }
    return h;
}

static void test_counts(void **state)
{
    cave *c = *state;
    uint32_t nv = 0, nt = 0, i;
    gr_vec3 *v;
    uint32_t *idx;
    unsigned char *used;
    gr_mesh m;
    gr_cave_rough_counts(&nv, &nt);
    assert_int_equal(nv, ROUGH_VERTS);
    assert_int_equal(nt, ROUGH_TRIS);
    assert_true(nt >= 120000u && nt <= 150000u); /* "about 130 k": 134 k of cave, 13.6 k of closed massif */
    assert_int_equal(c->m.n_verts, nv);
    assert_int_equal(c->m.n_tris, nt);
    /* Build writes exactly that much: guard cells past the end stay. */
    v = malloc((nv + 4) * sizeof *v);
    idx = malloc((3 * (size_t)nt + 4) * sizeof *idx);
    for (i = 0; i < 4; i++) {
        v[nv + i] = gr_v3(123.0f, 456.0f, 789.0f);
        idx[3 * nt + i] = 0xdeadbeefu;
    }
    gr_cave_rough_build(v, idx, &m);
    assert_int_equal(m.n_verts, nv);
    assert_int_equal(m.n_tris, nt);
    for (i = 0; i < 4; i++) {
        assert_true(v[nv + i].x == 123.0f && v[nv + i].y == 456.0f && v[nv + i].z == 789.0f);
        assert_int_equal(idx[3 * nt + i], 0xdeadbeefu);
    }
    gr_cave_rough_counts(NULL, &nt);
    gr_cave_rough_counts(&nv, NULL);
    gr_cave_rough_build(v, idx, NULL);
    assert_int_equal(nv, ROUGH_VERTS);
    assert_int_equal(nt, ROUGH_TRIS);
    used = calloc(nv, 1);
    for (i = 0; i < 3 * nt; i++) {
        used[idx[i]] = 1;
    }
    for (i = 0; i < nv; i++) {
        if (!used[i]) {
            fail_msg("vertex %u is on no triangle", (unsigned)i);
        }
    }
    free(used);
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
        assert_true(p.x >= -60.0f && p.x <= 60.0f);
        assert_true(p.y >= -42.0f && p.y <= 25.0f);
        assert_true(p.z >= -70.0f && p.z <= 2.5f);
        /* Below the cliff top only the cliff (receding by at most 0.5 m)
         * and the tunnels lie in front of the inner face. */
        if (p.z > 0.0f && p.y < 25.0f) {
            assert_true(p.z >= 2.0f || (fabsf(p.x) <= 2.25f && p.y >= -6.3f && p.y <= 1.0f));
        }
    }
    for (i = 0; i < c->m.n_tris; i++) {
        gr_vec3 a = c->v[c->idx[3 * i]], b = c->v[c->idx[3 * i + 1]], d = c->v[c->idx[3 * i + 2]];
        gr_vec3 n = gr_v3_cross(gr_v3_sub(b, a), gr_v3_sub(d, a));
        if (!(gr_v3_dot(n, n) > 1e-8f)) {
            fail_msg("triangle %u is degenerate", (unsigned)i);
        }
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
    memset(idx, 0x5a, 3 * (size_t)nt * sizeof *idx);
    gr_cave_rough_build(v, idx, &m);
    assert_memory_equal(v, c->v, nv * sizeof *v);
    assert_memory_equal(idx, c->idx, 3 * (size_t)nt * sizeof *idx);
    free(v);
    free(idx);
    sum = checksum(&c->m);
    if (sum != ROUGH_CHECKSUM) {
        fail_msg("rough cave checksum 0x%016llx, pinned 0x%016llx", (unsigned long long)sum,
                 (unsigned long long)ROUGH_CHECKSUM);
    }
}

/* The inner face (every triangle with all three vertices at z = 0): each
 * triangle faces -z (clockwise seen from +z) with a real area, so the
 * zipper never folds, and together they cover the mouth ring's polygon
 * less the two openings exactly. */
static void test_inner_face(void **state)
{
    cave *c = *state;
    double face = 0.0, ring = 0.0, holes = (2.0 * 1.3) + (4.5 * 4.5);
    uint32_t i, n_face = 0, first_ring = 0, n_ring = 0;
    for (i = 0; i < c->m.n_tris; i++) {
        gr_vec3 a = c->v[c->idx[3 * i]], b = c->v[c->idx[3 * i + 1]], d = c->v[c->idx[3 * i + 2]];
        double area2;
        if (a.z != 0.0f || b.z != 0.0f || d.z != 0.0f) {
            continue;
        }
        area2 = ((double)(b.x - a.x) * (double)(d.y - a.y))
                - ((double)(b.y - a.y) * (double)(d.x - a.x));
        if (!(area2 < -1e-9)) {
            fail_msg("inner-face triangle %u folds or faces +z (2A = %g)", (unsigned)i, area2);
        }
        face -= 0.5 * area2;
        n_face++;
    }
    assert_true(n_face > 400u);
    /* The mouth ring: the tube's first vertices, the run at z = 0 from 0. */
    while (first_ring + n_ring < c->m.n_verts && c->v[first_ring + n_ring].z == 0.0f) {
        n_ring++;
    }
    assert_true(n_ring >= 100u);
    for (i = 0; i < n_ring; i++) {
        gr_vec3 p = c->v[i], q = c->v[(i + 1) % n_ring];
        ring += 0.5 * (((double)p.x * (double)q.y) - ((double)q.x * (double)p.y));
    }
    ring = fabs(ring);
    if (fabs(face - (ring - holes)) > 1e-4 * ring) {
        fail_msg("inner face %g m^2, mouth ring %g less the openings %g", face, ring, holes);
    }
}

static int in_rect(const float *r, float x, float y, float tol)
{
    return x >= r[0] - tol && x <= r[1] + tol && y >= r[2] - tol && y <= r[3] + tol;
}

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

/* 3200 random rays from eight points all over the chamber (exhaustive
 * any-hit): each hits rock or leaves through an opening; a few do leave
 * (the openings are clear), and rays aimed at them from inside do. */
static void test_closed_from_inside(void **state)
{
    cave *c = *state;
    static const float pts[][3] = {{0.0f, 1.5f, -22.0f}, {0.0f, 10.0f, -25.0f},
                                   {5.0f, 0.5f, -40.0f}, {-4.0f, -10.0f, -12.0f},
                                   {0.0f, -30.0f, -50.0f}, {2.0f, 4.0f, -2.0f},
                                   {0.0f, 0.4f, -0.5f}, {0.0f, -4.0f, -0.5f}};
    size_t k;
    int i, escaped = 0;
    gr_ray r;
    for (k = 0; k < sizeof pts / sizeof pts[0]; k++) {
        gr_vec3 o = gr_v3(pts[k][0], pts[k][1], pts[k][2]);
        gr_test_seed(300u + k);
        for (i = 0; i < 400; i++) {
            r = gr_test_ray(o, gr_test_rnd_dir(), 0.0f, INFINITY);
            if (!gr_mesh_occluded(&c->m, &r)) {
                assert_escape_through_hole(r);
                escaped++;
            }
        }
    }
    assert_true(escaped > 0);
    /* Through both openings, from inside, and the rock band between. */
    r = gr_test_ray(gr_v3(0.0f, 0.4f, -10.0f), gr_v3(0.0f, 0.0f, 1.0f), 0.0f, 20.0f);
    assert_int_equal(gr_mesh_occluded(&c->m, &r), 0);
    r = gr_test_ray(gr_v3(0.0f, -4.0f, -10.0f), gr_v3(0.0f, 0.0f, 1.0f), 0.0f, 20.0f);
    assert_int_equal(gr_mesh_occluded(&c->m, &r), 0);
    r = gr_test_ray(gr_v3(0.0f, -1.0f, -10.0f), gr_v3(0.0f, 0.0f, 1.0f), 0.0f, 20.0f);
    assert_int_equal(gr_mesh_occluded(&c->m, &r), 1);
    /* From the sky: the cliff top. */
    r = gr_test_ray(gr_v3(3.0f, 100.0f, -30.0f), gr_v3(0.0f, -1.0f, 0.0f), 0.0f, INFINITY);
    assert_int_equal(gr_mesh_occluded(&c->m, &r), 1);
}

/* ---- closed surface: every edge met once, the other way ------------------ */

typedef struct edge {
    float p[6]; /* from (x, y, z) to (x, y, z) */
    uint32_t tri;
} edge;

static int cmp_edge(const void *a, const void *b)
{
    const float *p = ((const edge *)a)->p, *q = ((const edge *)b)->p;
    int i;
    for (i = 0; i < 6; i++) {
        if (p[i] != q[i]) {
            return (p[i] < q[i]) ? -1 : 1;
        }
    }
    return 0;
}

/* On the mesh's open outline: the massif's foot at y = -40 (round the
 * cliff, the side walls and the back wall); its sides, back and top are
 * closed. */
static int on_outline(const float *p)
{
    return p[1] == -40.0f && p[4] == -40.0f &&
           (p[2] >= 2.0f || p[5] >= 2.0f || fabsf(p[0]) == 60.0f || p[2] == -70.0f);
}

/* No cracks, no T-junctions: each edge off the outline is met, by
 * position, by exactly one edge running the other way, and no two run
 * the same way (sorted, then binary search: 400 k edges). */
static void test_closed_surface(void **state)
{
    cave *c = *state;
    uint32_t ne = 3 * c->m.n_tris, e;
    edge *es = malloc(ne * sizeof *es);
    for (e = 0; e < ne; e++) {
        uint32_t t = e / 3, k = e % 3;
        gr_vec3 a = c->v[c->idx[3 * t + k]], b = c->v[c->idx[3 * t + (k + 1) % 3]];
        es[e].p[0] = a.x;
        es[e].p[1] = a.y;
        es[e].p[2] = a.z;
        es[e].p[3] = b.x;
        es[e].p[4] = b.y;
        es[e].p[5] = b.z;
        es[e].tri = t;
    }
    qsort(es, ne, sizeof *es, cmp_edge);
    for (e = 0; e < ne; e++) {
        edge key;
        int want = on_outline(es[e].p) ? 0 : 1;
        int found;
        memcpy(key.p, es[e].p + 3, 3 * sizeof(float));
        memcpy(key.p + 3, es[e].p, 3 * sizeof(float));
        found = bsearch(&key, es, ne, sizeof *es, cmp_edge) != NULL;
        if (found != want || (e + 1 < ne && cmp_edge(&es[e], &es[e + 1]) == 0)) {
            fail_msg("edge (%g %g %g) - (%g %g %g) of triangle %u: opposite %d, want %d",
                     (double)es[e].p[0], (double)es[e].p[1], (double)es[e].p[2],
                     (double)es[e].p[3], (double)es[e].p[4], (double)es[e].p[5],
                     (unsigned)es[e].tri, found, want);
        }
    }
    free(es);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_counts),
        cmocka_unit_test(test_valid_and_bounded),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_inner_face),
        cmocka_unit_test(test_closed_from_inside),
        cmocka_unit_test(test_closed_surface),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
