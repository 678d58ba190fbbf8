/*
 * test_transport.c - the paper's transmitted light (transport/), fast path
 * and reference integrator, against what can be known without them:
 *   - the closed form of single scattering in a homogeneous layer lit by a
 *     refracted directional sun (docs/transport.md derives it), evaluated
 *     here in double with our own Fresnel and Snell written out again;
 *   - the reference converging to it as spp grows;
 *   - sigma_s = 0: no scattering at all;
 *   - a closed box: no transmitted light at all;
 *   - a box whose only opening is under the water: light still arrives,
 *     and the underwater wall's shadow, which the paper's above-water test
 *     misses;
 *   - (the sky's parts against their closed forms: test_closed_form.c);
 *   - a closed box beside the open sea, its wall between two grid nodes:
 *     no light inside (exactly), which the fields read with the rock as a
 *     wall keep and plain linear weights do not (walls.c);
 *   - determinism of the precompute for any split of the work.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "grotto/optics.h"
#include "grotto/transport.h"
#include "gr_test.h"

#define PI 3.14159265358979323846

typedef struct world {
    gr_scene s;
    gr_mesh mesh;
    gr_vec3 verts[64];
    uint32_t idx[3 * 64];
    gr_sky sky;
    gr_transport tr;
    void *mem;
} world;

/* *dst = *src, with dst's mesh pointing at dst's own arrays (set up
 * neither). */
static void world_copy(world *dst, const world *src)
{
    *dst = *src;
    dst->mesh.verts = dst->verts;
    dst->mesh.idx = dst->idx;
}

/* An open sea, sun only (black sky), no floor light, paper's defaults
 * otherwise; grids small so the precompute is quick. */
static void open_sea(world *w)
{
    gr_error err;
    memset(w, 0, sizeof *w);
    gr_scene_default(&w->s);
    w->s.cave.builtin = 0;
    w->s.cave.none = 1;
    w->s.sky.kind = GR_SKY_CONSTANT;
    w->s.sky.color = gr_v3(0.0f, 0.0f, 0.0f);
    w->s.sun.direction = gr_sun_direction_from_angles(50.0f, 30.0f);
    w->s.sun.radiance = gr_v3(10.0f, 20.0f, 30.0f);
    w->s.sun.angular_radius = 0.0f;
    w->s.water.sigma_a = gr_v3(0.2f, 0.05f, 0.01f);
    w->s.water.sigma_s = gr_v3(0.03f, 0.06f, 0.1f);
    w->s.water.g = 0.7f;
    w->s.water.depth = 20.0f;
    w->s.water.floor_albedo = gr_v3(0.0f, 0.0f, 0.0f);
    w->s.render.floor_grid[0] = w->s.render.floor_grid[1] = 3;
    w->s.render.volume_grid[0] = w->s.render.volume_grid[1] = 3;
    w->s.render.volume_grid[2] = 5;
    w->s.render.rays = 512;
    w->mesh.verts = w->verts;
    w->mesh.idx = w->idx;
    assert_int_equal(gr_sky_init(&w->sky, &w->s.sky, &w->s.sun, NULL, &err), GR_OK);
}

static void setup(world *w)
{
    gr_error err;
    w->s.render.extent_auto = 0;
    assert_int_equal(gr_sky_init(&w->sky, &w->s.sky, &w->s.sun, NULL, &err), GR_OK);
    gr_test_transport_init(&w->tr, &w->mem, &w->s, &w->mesh);
    gr_transport_precompute(&w->tr, 0, gr_transport_points(&w->tr));
    gr_transport_set_sky(&w->tr, &w->sky);
}

static void teardown(world *w) { free(w->mem); }

/* ---- the sun's closed form (docs/transport.md, "Closed forms: the oracles") ---- */

static double chan(gr_vec3 v, int c) { return (double)((c == 0) ? v.x : (c == 1) ? v.y : v.z); }

/* Cosine of the refracted angle for incidence cosine c into index n. */
static double snell_cos(double c, double n) { return sqrt(1.0 - (1.0 - c * c) / (n * n)); }

/* Radiance reaching the eye along view direction d (down) from single
 * scattering of the sun in a layer of depth D (physical form):
 *   L = T_v / n^2 * sigma_s * E_w * p(cos) * (1 - exp(-k L)) / k,
 *   E_w = E_sun T_s cos_s / cos_s', k = sigma_t (1 + mu_v / mu_s),
 *   L = D / mu_v. */
static double closed_form(const world *w, const double d[3], int c)
{
    const gr_scene *s = &w->s;
    double n = (double)s->water.ior;
    double sun[3] = {(double)s->sun.direction.x, (double)s->sun.direction.y, (double)s->sun.direction.z};
    double cos_v = -d[1], cos_s = sun[1];
    double mu_v = snell_cos(cos_v, n), mu_s = snell_cos(cos_s, n);
    double tv = 1.0 - gr_test_fresnel(cos_v, 1.0, n), ts = 1.0 - gr_test_fresnel(cos_s, 1.0, n);
    double sa = chan(s->water.sigma_a, c), ss = chan(s->water.sigma_s, c);
    double es = chan(s->sun.radiance, c);
    double st = sa + ss, k = st * (1.0 + mu_v / mu_s), len = (double)s->water.depth / mu_v;
    /* refracted directions: horizontal parts shrink by 1/n */
    double wv[3] = {d[0] / n, -mu_v, d[2] / n};
    double ws[3] = {sun[0] / n, mu_s, sun[2] / n};
    double ct = wv[0] * ws[0] + wv[1] * ws[1] + wv[2] * ws[2];
    double g = (double)s->water.g;
    double ph = (1.0 - g * g) / (4.0 * PI * pow(1.0 + g * g - 2.0 * g * ct, 1.5));
    double ew = es * ts * cos_s / mu_s;
    return tv / (n * n) * ss * ew * ph * (1.0 - exp(-k * len)) / k;
}


static const double views[4][3] = {
    {0.0, -1.0, 0.0}, {0.3, -0.8, 0.2}, {-0.5, -0.4, 0.1}, {0.1, -0.3, -0.6}};

static void unit(const double in[3], double out[3], gr_vec3 *f)
{
    double l = sqrt(in[0] * in[0] + in[1] * in[1] + in[2] * in[2]);
    out[0] = in[0] / l;
    out[1] = in[1] / l;
    out[2] = in[2] / l;
    *f = gr_v3((float)out[0], (float)out[1], (float)out[2]);
}

static void test_fast_matches_closed_form(void **state)
{
    world w;
    int v = 0, c = 0;
    (void)state;
    open_sea(&w);
    setup(&w);
    for (v = 0; v < 4; v++) {
        double d[3];
        gr_vec3 df;
        gr_tr_parts o;
        unit(views[v], d, &df);
        gr_transport_pixel(&w.tr, gr_v3(1.0f, 0.0f, 2.0f), df, NULL, NULL, &o);
        for (c = 0; c < 3; c++) {
            double want = closed_form(&w, d, c), got = chan(o.scat_sun, c);
            assert_true(want > 1e-6);
            /* The steps integrate the exponentials exactly, so only float
             * rounding separates them. */
            assert_true(fabs(got - want) <= 2e-4 * want);
            assert_true(chan(o.scat_sky, c) == 0.0);
            assert_true(chan(o.floor_sun, c) == 0.0 && chan(o.floor_sky, c) == 0.0);
        }
    }
    teardown(&w);
}

static void test_reference_converges(void **state)
{
    world w;
    static const int spp[4] = {4, 16, 64, 1024};
    double err[4];
    int k = 0, v = 0, c = 0;
    (void)state;
    open_sea(&w);
    setup(&w);
    for (k = 0; k < 4; k++) {
        double e = 0.0;
        for (v = 0; v < 4; v++) {
            double d[3];
            gr_vec3 df;
            uint64_t key = 0;
            for (key = 0; key < 8; key++) {
                gr_tr_parts o;
                unit(views[v], d, &df);
                gr_transport_reference(&w.tr, &w.sky, gr_v3(1.0f, 0.0f, 2.0f), df, spp[k], key,
                                       NULL, NULL, &o);
                for (c = 0; c < 3; c++) {
                    double want = closed_form(&w, d, c);
                    double r = (chan(o.scat_sun, c) - want) / want;
                    e += r * r;
                }
            }
        }
        err[k] = sqrt(e / (4.0 * 8.0 * 3.0));
        print_message("reference, spp %4d: relative RMS error %.3g\n", spp[k], err[k]);
    }
    for (k = 1; k < 4; k++) {
        assert_true(err[k] < err[k - 1]);
    }
    assert_true(err[3] < 1e-3);
    teardown(&w);
}

/* The ruler converges for every part: over 32 seeds (pixel keys) at one
 * open-water pixel, each part's standard deviation must fall as
 * 1/sqrt(spp), so 16 times the samples gives 0.25 times the spread; the
 * check allows 0.35 (the spread of a spread measured on 32 seeds is
 * about 1/sqrt(64) = 12 %). With g = 0 and g = 0.9, a sky and a sun
 * (with a disc, so its directions are sampled too) together, and the
 * multiply scattered part (its spp paths). A part that is exact (no
 * spread at 256 spp) must stay exact. */
static void part_values(const gr_tr_parts *o, double v[5])
{
    v[0] = (double)o->floor_sky.z;
    v[1] = (double)o->floor_sun.z;
    v[2] = (double)o->scat_sky.z;
    v[3] = (double)o->scat_sun.z;
    v[4] = (double)o->multi.z;
}

static void test_reference_spread_falls(void **state)
{
    static const char *names[5] = {"floor-sky", "floor-sun", "scatter-sky", "scatter-sun",
                                   "multiple"};
    static const float gs[2] = {0.0f, 0.9f};
    static const int spp[2] = {256, 4096};
    enum { SEEDS = 32 };
    int gi = 0, k = 0, q = 0, i = 0;
    (void)state;
    for (gi = 0; gi < 2; gi++) {
        world w;
        double sd[2][5];
        gr_vec3 d = gr_v3_normalize(gr_v3(0.3f, -1.0f, 0.2f));
        open_sea(&w);
        w.s.sky.color = gr_v3(1.0f, 1.0f, 1.0f);
        w.s.water.floor_albedo = gr_v3(0.5f, 0.5f, 0.5f);
        w.s.water.depth = 5.0f;
        w.s.water.g = gs[gi];
        w.s.sun.angular_radius = 2.0f;
        w.s.render.multiple = 1;
        setup(&w);
        for (k = 0; k < 2; k++) {
            double sum[5] = {0, 0, 0, 0, 0}, sum2[5] = {0, 0, 0, 0, 0};
            for (i = 0; i < SEEDS; i++) {
                gr_tr_parts o;
                double v[5];
                gr_transport_reference(&w.tr, &w.sky, gr_v3(0.0f, 0.0f, 0.0f), d, spp[k],
                                       (uint64_t)(1000 * k + i), NULL, NULL, &o);
                part_values(&o, v);
                for (q = 0; q < 5; q++) {
                    sum[q] += v[q];
                    sum2[q] += v[q] * v[q];
                }
            }
            for (q = 0; q < 5; q++) {
                double m = sum[q] / SEEDS, var = (sum2[q] - SEEDS * m * m) / (SEEDS - 1);
                assert_true(m > 0.0);
                sd[k][q] = (var > 0.0) ? sqrt(var) : 0.0;
                /* (a spread below float rounding of the mean is none) */
                if (sd[k][q] < 1e-6 * m) {
                    sd[k][q] = 0.0;
                }
            }
        }
        for (q = 0; q < 5; q++) {
            print_message("reference, g %.1f, %-11s: sd %.3g at 256 spp, %.3g at 4096 (ratio %.3f; "
                          "ideal 0.25)\n",
                          (double)gs[gi], names[q], sd[0][q], sd[1][q],
                          sd[0][q] > 0.0 ? sd[1][q] / sd[0][q] : 0.0);
            if (sd[0][q] == 0.0) {
                assert_true(sd[1][q] == 0.0);
            } else {
                assert_true(sd[1][q] <= 0.35 * sd[0][q]);
            }
        }
        teardown(&w);
    }
}

static void test_no_scattering_without_sigma_s(void **state)
{
    world w;
    gr_tr_parts o, r;
    (void)state;
    open_sea(&w);
    w.s.water.sigma_s = gr_v3(0.0f, 0.0f, 0.0f);
    w.s.sky.color = gr_v3(1.0f, 1.0f, 1.0f);
    w.s.water.floor_albedo = gr_v3(0.5f, 0.5f, 0.5f);
    setup(&w);
    gr_transport_pixel(&w.tr, gr_v3(0.0f, 0.0f, 0.0f), gr_v3_normalize(gr_v3(0.2f, -1.0f, 0.1f)),
                       NULL, NULL, &o);
    gr_transport_reference(&w.tr, &w.sky, gr_v3(0.0f, 0.0f, 0.0f),
                           gr_v3_normalize(gr_v3(0.2f, -1.0f, 0.1f)), 64, 1, NULL, NULL, &r);
    assert_true(o.scat_sun.x == 0.0f && o.scat_sun.y == 0.0f && o.scat_sun.z == 0.0f);
    assert_true(o.scat_sky.x == 0.0f && o.scat_sky.y == 0.0f && o.scat_sky.z == 0.0f);
    assert_true(r.scat_sun.x == 0.0f && r.scat_sun.y == 0.0f && r.scat_sun.z == 0.0f);
    assert_true(r.scat_sky.x == 0.0f && r.scat_sky.y == 0.0f && r.scat_sky.z == 0.0f);
    /* ... while the floor is lit, so the test could see light. */
    assert_true(o.floor_sun.z > 0.0f && o.floor_sky.z > 0.0f);
    assert_true(r.floor_sun.z > 0.0f && r.floor_sky.z > 0.0f);
    teardown(&w);
}

/* Two triangles of the rectangle a, a + u, a + u + v, a + v. */
static void quad(world *w, gr_vec3 a, gr_vec3 u, gr_vec3 v)
{
    uint32_t b = w->mesh.n_verts, t = w->mesh.n_tris;
    w->verts[b] = a;
    w->verts[b + 1] = gr_v3_add(a, u);
    w->verts[b + 2] = gr_v3_add(gr_v3_add(a, u), v);
    w->verts[b + 3] = gr_v3_add(a, v);
    w->idx[3 * t] = b;
    w->idx[3 * t + 1] = b + 1;
    w->idx[3 * t + 2] = b + 2;
    w->idx[3 * t + 3] = b;
    w->idx[3 * t + 4] = b + 2;
    w->idx[3 * t + 5] = b + 3;
    w->mesh.n_verts += 4;
    w->mesh.n_tris += 2;
}

/* A box x, z in [-10, 10], y in [-30, 10] round the water, the floor at
 * y = -20 inside it; hole = 1 leaves an opening x in [-3, 3], y in
 * [-8, -2] in its +z wall, all under the water. */
static void box(world *w, int hole)
{
    const float X = 10.0f, Y0 = -30.0f, Y1 = 10.0f;
    w->s.cave.none = 0;
    w->s.water.depth = 20.0f;
    w->mesh.n_verts = w->mesh.n_tris = 0;
    quad(w, gr_v3(-X, Y0, -X), gr_v3(2 * X, 0, 0), gr_v3(0, 0, 2 * X));  /* bottom */
    quad(w, gr_v3(-X, Y1, -X), gr_v3(2 * X, 0, 0), gr_v3(0, 0, 2 * X));  /* roof */
    quad(w, gr_v3(-X, Y0, -X), gr_v3(0, 0, 2 * X), gr_v3(0, Y1 - Y0, 0)); /* -x */
    quad(w, gr_v3(X, Y0, -X), gr_v3(0, 0, 2 * X), gr_v3(0, Y1 - Y0, 0));  /* +x */
    quad(w, gr_v3(-X, Y0, -X), gr_v3(2 * X, 0, 0), gr_v3(0, Y1 - Y0, 0)); /* -z */
    if (!hole) {
        quad(w, gr_v3(-X, Y0, X), gr_v3(2 * X, 0, 0), gr_v3(0, Y1 - Y0, 0));
    } else {
        quad(w, gr_v3(-X, Y0, X), gr_v3(7.0f, 0, 0), gr_v3(0, Y1 - Y0, 0));
        quad(w, gr_v3(3.0f, Y0, X), gr_v3(7.0f, 0, 0), gr_v3(0, Y1 - Y0, 0));
        quad(w, gr_v3(-3.0f, Y0, X), gr_v3(6.0f, 0, 0), gr_v3(0, -8.0f - Y0, 0));
        quad(w, gr_v3(-3.0f, -2.0f, X), gr_v3(6.0f, 0, 0), gr_v3(0, Y1 + 2.0f, 0));
    }
    /* grids over the inside, a node every metre at the floor */
    w->s.render.extent_auto = 0;
    w->s.render.extent[0] = w->s.render.extent[1] = -9.5f;
    w->s.render.extent[2] = w->s.render.extent[3] = 9.5f;
    w->s.render.floor_grid[0] = w->s.render.floor_grid[1] = 20;
    w->s.render.volume_grid[0] = w->s.render.volume_grid[1] = 6;
    w->s.render.volume_grid[2] = 4;
    w->s.render.rays = 1024;
}

static double sum_parts(const gr_tr_parts *o)
{
    gr_vec3 t = gr_v3_add(gr_v3_add(o->floor_sun, o->floor_sky), gr_v3_add(o->scat_sun, o->scat_sky));
    return (double)t.x + (double)t.y + (double)t.z;
}

static void lit_everything(world *w)
{
    w->s.sky.color = gr_v3(1.0f, 1.0f, 1.0f);
    w->s.water.floor_albedo = gr_v3(0.5f, 0.5f, 0.5f);
    w->s.sun.direction = gr_sun_direction_from_angles(70.0f, 180.0f); /* from +z */
}

static void test_closed_box_is_dark(void **state)
{
    world w;
    int i = 0;
    (void)state;
    open_sea(&w);
    lit_everything(&w);
    box(&w, 0);
    setup(&w);
    for (i = 0; i < 9; i++) {
        gr_tr_parts o, r;
        gr_vec3 x = gr_v3((float)(i % 3) * 4.0f - 4.0f, 0.0f, (float)(i / 3) * 4.0f - 4.0f);
        gr_vec3 d = gr_v3_normalize(gr_v3(0.1f * (float)i - 0.4f, -1.0f, 0.2f));
        gr_transport_pixel(&w.tr, x, d, NULL, NULL, &o);
        gr_transport_reference(&w.tr, &w.sky, x, d, 64, (uint64_t)i, NULL, NULL, &r);
        assert_true(sum_parts(&o) == 0.0);
        assert_true(sum_parts(&r) == 0.0);
    }
    teardown(&w);
}

/* The walls' masks over every point (the renderer's "walls" step). */
static void walls(world *w)
{
    uint32_t n = gr_transport_walls_items(&w->tr);
    gr_transport_walls_nodes(&w->tr, 0, n);
    gr_transport_walls_cells(&w->tr, 0, n);
    w->tr.walls_ready = (n > 0);
}

/* The six faces of the box [lo, hi], wound to face out of it (out = 1:
 * a block of rock) or into it (0: a hollow in the rock). */
static void cuboid(world *w, gr_vec3 lo, gr_vec3 hi, int out)
{
    gr_vec3 e = gr_v3_sub(hi, lo);
    gr_vec3 ex = gr_v3(e.x, 0, 0), ey = gr_v3(0, e.y, 0), ez = gr_v3(0, 0, e.z);
    /* u x v = the face's outward normal of the box; swapped for a hollow */
    gr_vec3 f[6][3] = {{lo, ex, ez}, {gr_v3(lo.x, hi.y, lo.z), ez, ex},
                       {lo, ez, ey}, {gr_v3(hi.x, lo.y, lo.z), ey, ez},
                       {lo, ey, ex}, {gr_v3(lo.x, lo.y, hi.z), ex, ey}};
    int k = 0;
    for (k = 0; k < 6; k++) {
        quad(w, f[k][0], out ? f[k][1] : f[k][2], out ? f[k][2] : f[k][1]);
    }
}

/* A closed hollow x in [-10, -0.2] (z in [-10, 10], y in [-30, 10]) in
 * the open sea, its wall by the sea 0.2 m thick (x in [-0.2, 0]), and
 * grids over x, z in [-4.5, 4.5] with a node a metre, so that the wall
 * runs between the floor's nodes x = -0.5 and 0.5, and the volume's cells
 * straddle it too. Inside the hollow no light arrives at all: with the
 * walls every part is exactly 0 up to the wall; linear weights lend the
 * lit nodes' light across it. Far from the wall the cells are clean and
 * the two read the same bits. */
static void test_walls_keep_light_out(void **state)
{
    world w, lin;
    int i = 0;
    double leak = 0.0;
    (void)state;
    open_sea(&w);
    lit_everything(&w);
    w.s.cave.none = 0;
    cuboid(&w, gr_v3(-10.0f, -30.0f, -10.0f), gr_v3(-0.2f, 10.0f, 10.0f), 0);
    cuboid(&w, gr_v3(-10.5f, -30.5f, -10.5f), gr_v3(0.0f, 10.5f, 10.5f), 1);
    w.s.render.extent_auto = 0;
    w.s.render.extent[0] = w.s.render.extent[1] = -4.5f;
    w.s.render.extent[2] = w.s.render.extent[3] = 4.5f;
    w.s.render.floor_grid[0] = w.s.render.floor_grid[1] = 10;
    w.s.render.volume_grid[0] = w.s.render.volume_grid[1] = 10;
    w.s.render.volume_grid[2] = 4;
    w.s.render.rays = 256;
    world_copy(&lin, &w);
    lin.s.render.linear_reads = 1;
    setup(&w);
    setup(&lin);
    walls(&w);
    walls(&lin);
    assert_int_equal(gr_transport_walls_items(&lin.tr), 0);
    assert_true(w.tr.walls_ready);
    for (i = 0; i < 8; i++) {
        gr_tr_parts o, l;
        /* the surface points 0.05 to 0.26 m inside the wall, looking
         * down and slanting away from it (the floor and the steps stay in
         * the hollow, in the cells by the wall) */
        gr_vec3 x = gr_v3(-0.25f - 0.03f * (float)i, 0.0f, -3.0f + 0.8f * (float)i);
        gr_vec3 d = gr_v3_normalize(gr_v3(-0.1f * (float)(i % 3), -1.0f, 0.1f));
        gr_transport_pixel(&w.tr, x, d, NULL, NULL, &o);
        gr_transport_pixel(&lin.tr, x, d, NULL, NULL, &l);
        assert_true(sum_parts(&o) == 0.0);
        leak += sum_parts(&l);
    }
    print_message("inside the box, by the wall: linear weights let in %.4g, the walls 0\n", leak);
    assert_true(leak > 0.0); /* the test can fail: the plain weights leak */
    for (i = 0; i < 4; i++) {
        /* 2.3 m and more from the wall: clean cells, the same bits */
        gr_tr_parts o, l;
        gr_vec3 x = gr_v3(2.3f + 0.5f * (float)i, 0.0f, -2.0f + 1.1f * (float)i);
        gr_vec3 d = gr_v3_normalize(gr_v3(0.05f, -1.0f, 0.1f));
        gr_transport_pixel(&w.tr, x, d, NULL, NULL, &o);
        gr_transport_pixel(&lin.tr, x, d, NULL, NULL, &l);
        assert_true(sum_parts(&o) > 0.0);
        assert_memory_equal(&o, &l, sizeof o);
    }
    teardown(&w);
    teardown(&lin);
}

static void test_underwater_opening(void **state)
{
    world full, paper;
    gr_tr_parts o, r, rp;
    gr_vec3 x = gr_v3(0.0f, 0.0f, 7.0f), d = gr_v3(0.0f, -1.0f, 0.0f);
    (void)state;
    open_sea(&full);
    lit_everything(&full);
    box(&full, 1);
    world_copy(&paper, &full);
    paper.s.render.above_water_only = 1;
    setup(&full);
    setup(&paper);
    /* Straight down at z = 7, 3 m from the wall with the opening: the
     * floor there sees the sky through the opening (directions 9.5 to 14
     * degrees from the vertical toward +z), so it glows. */
    gr_transport_pixel(&full.tr, x, d, NULL, NULL, &o);
    gr_transport_reference(&full.tr, &full.sky, x, d, 4096, 7, NULL, NULL, &r);
    gr_transport_reference(&paper.tr, &paper.sky, x, d, 4096, 7, NULL, NULL, &rp);
    print_message("under the opening: fast floor-sky %.4g, reference %.4g, paper's test %.4g\n",
                  (double)o.floor_sky.z, (double)r.floor_sky.z, (double)rp.floor_sky.z);
    assert_true(r.floor_sky.z > 0.0f);
    assert_true(o.floor_sky.z > 0.0f);
    assert_true(r.scat_sky.z > 0.0f);
    /* The paper tests only above the water, so every direction whose
     * surface point lies outside the box counts as lit, the wall below
     * the waterline notwithstanding: far more light than the opening
     * lets in. */
    assert_true(rp.floor_sky.z > 2.0f * r.floor_sky.z);
    /* The sun at 70 degrees from +z: its refracted beam through the
     * opening reaches the floor near the wall... */
    {
        gr_vec3 p = gr_v3(0.0f, -20.0f, 7.0f);
        /* (a delta sun: all or nothing) */
        int vis_full = gr_transport_sun_visible(&full.tr, p) == GR_R(1.0);
        int vis_paper = gr_transport_sun_visible(&paper.tr, p) == GR_R(1.0);
        /* from (0,-20,7) toward the sun: tan(20.5 deg) * 20 = 7.5 m of
         * horizontal travel; it meets the wall z = 10 at y = -12, below
         * the opening: rock in the full test, ignored by the paper's. */
        assert_int_equal(vis_full, 0);
        assert_int_equal(vis_paper, 1);
    }
    teardown(&full);
    teardown(&paper);
}

/* ---- the sun as a disc: the penumbra of a straight edge ----
 * A plate at height H above the water covers x > 0; the floor is D deep.
 * A floor point p sees the air direction a of the sun's disc through
 * P' = p + (D / w.y) w (w = a refracted) unless P'.x + H a.x / a.y > 0.
 * The visible fraction of the disc (uniform in solid angle) is computed
 * here in double by a fine product rule over the disc, with this file's
 * own Snell, and both methods must match it across the penumbra. */
static double disc_fraction(const world *w, double px, double depth, double height)
{
    const int nu = 400, nv = 400;
    double n = (double)w->s.water.ior, r = (double)w->s.sun.angular_radius * PI / 180.0;
    gr_vec3 sf = gr_v3_normalize(w->s.sun.direction);
    double c[3] = {(double)sf.x, (double)sf.y, (double)sf.z}, e1[3], e2[3], l = 0;
    double sh = sin(0.5 * r);
    int i = 0, j = 0, vis = 0;
    /* any orthonormal pair across c */
    e1[0] = c[2];
    e1[1] = 0.0;
    e1[2] = -c[0];
    l = sqrt(e1[0] * e1[0] + e1[2] * e1[2]);
    e1[0] /= l;
    e1[2] /= l;
    e2[0] = c[1] * e1[2] - c[2] * e1[1];
    e2[1] = c[2] * e1[0] - c[0] * e1[2];
    e2[2] = c[0] * e1[1] - c[1] * e1[0];
    for (i = 0; i < nu; i++) {
        /* uniform in solid angle: sin(alpha / 2) = sqrt(u) sin(r / 2) */
        double s = sqrt((i + 0.5) / nu) * sh, al = 2.0 * asin(s);
        for (j = 0; j < nv; j++) {
            double ph = 2.0 * PI * (j + 0.5) / nv, a[3], wx, wy;
            int k = 0;
            for (k = 0; k < 3; k++) {
                a[k] = cos(al) * c[k] + sin(al) * (cos(ph) * e1[k] + sin(ph) * e2[k]);
            }
            wx = a[0] / n;
            wy = sqrt(1.0 - (a[0] * a[0] + a[2] * a[2]) / (n * n));
            if (px + depth * wx / wy + height * a[0] / a[1] < 0.0) {
                vis++;
            }
        }
    }
    return (double)vis / (double)(nu * nv);
}

static void test_sun_disc_penumbra(void **state)
{
    const double D = 2.0, H = 5.0;
    world w, far;
    gr_tr_parts o;
    double x0 = 0, width = 0, lit = 0, dark = 0, norm = 0, worst_fast = 0, worst_ref = 0;
    int i = 0, inside = 0;
    (void)state;
    open_sea(&w);
    w.s.cave.none = 0;
    w.s.water.depth = (float)D;
    w.s.water.floor_albedo = gr_v3(0.5f, 0.5f, 0.5f);
    w.s.sun.direction = gr_sun_direction_from_angles(60.0f, 90.0f);
    w.s.sun.angular_radius = 3.0f;
    quad(&w, gr_v3(0.0f, (float)H, -100.0f), gr_v3(0.0f, 0.0f, 200.0f), gr_v3(100.0f, 0.0f, 0.0f));
    setup(&w);
    /* where the disc's centre grazes the edge, and the penumbra's width
     * from the geometry: the centre's ray moved by +-r at the edge */
    {
        /* The sun lies toward +x (azimuth 90), over the plate: its rays at polar angle th
         * in the air (th' in the water) from p reach the plate's height
         * shifted by D tan th' + H tan th, so the edge's shadow moves by
         * that difference between the disc's near and far rims. */
        gr_vec3 a = w.tr.sun.dir, wv = w.tr.sun_w;
        double r = 3.0 * PI / 180.0, th = acos((double)a.y), n = (double)w.s.water.ior;
        double lo = D * tan(asin(sin(th - r) / n)) + H * tan(th - r);
        double hi = D * tan(asin(sin(th + r) / n)) + H * tan(th + r);
        assert_true(fabs((double)a.z) < 1e-6 && a.x > 0.0f);
        x0 = -(D * (double)wv.x / (double)wv.y + H * (double)a.x / (double)a.y);
        width = hi - lo;
        lit = -hi; /* x below this sees the whole disc past the edge */
        dark = -lo; /* x above it, none of it */
        print_message("penumbra from the disc's geometry: x in [%.4f, %.4f] m (%.4f wide), "
                      "the centre's edge at %.4f\n",
                      lit, dark, width, x0);
    }
    world_copy(&far, &w);
    gr_transport_reference(&w.tr, &w.sky, gr_v3((float)(x0 - 2.0 * width), 0.0f, 0.0f),
                           gr_v3(0.0f, -1.0f, 0.0f), 1024, 1, NULL, NULL, &o);
    norm = (double)o.floor_sun.y;
    assert_true(norm > 0.0);
    for (i = -8; i <= 8; i++) {
        double x = x0 + 0.6 * width * (double)i / 8.0;
        double want = disc_fraction(&w, x, D, H);
        double fast = (double)gr_transport_sun_visible(&w.tr, gr_v3((float)x, (float)-D, 0.0f));
        double ref = 0;
        gr_transport_reference(&w.tr, &w.sky, gr_v3((float)x, 0.0f, 0.0f),
                               gr_v3(0.0f, -1.0f, 0.0f), 4096, (uint64_t)(i + 100), NULL, NULL, &o);
        ref = (double)o.floor_sun.y / norm;
        print_message("  x %+.4f: disc visible %.4f, fast %.4f, reference %.4f\n", x, want, fast,
                      ref);
        worst_fast = fmax(worst_fast, fabs(fast - want));
        worst_ref = fmax(worst_ref, fabs(ref - want));
        inside += (want > 0.0 && want < 1.0);
    }
    print_message("  worst |error|: fast %.4f (16 directions), reference %.4f (4096)\n", worst_fast,
                  worst_ref);
    /* the oracle's penumbra is as wide as the geometry says: fully lit
     * and fully dark just outside half the width, neither just inside */
    assert_true(inside >= 13); /* samples 0.075 widths apart: 13 within half a width */
    assert_true(disc_fraction(&w, lit - 0.01 * width, D, H) == 1.0);
    assert_true(disc_fraction(&w, dark + 0.01 * width, D, H) == 0.0);
    assert_true(disc_fraction(&w, lit + 0.05 * width, D, H) < 1.0);
    assert_true(disc_fraction(&w, dark - 0.05 * width, D, H) > 0.0);
    /* 16 directions in 4 rings: a straight edge's fraction to within one
     * direction and a half (1.5 / 16); the reference to its noise */
    assert_true(worst_fast <= 1.5 / 16.0);
    assert_true(worst_ref <= 0.01);
    /* a delta sun: a step at the centre's edge */
    w.s.sun.angular_radius = 0.0f;
    teardown(&w);
    setup(&w);
    assert_true(gr_transport_sun_visible(&w.tr, gr_v3((float)(x0 - 0.01 * width), (float)-D, 0.0f)) ==
                GR_R(1.0));
    assert_true(gr_transport_sun_visible(&w.tr, gr_v3((float)(x0 + 0.01 * width), (float)-D, 0.0f)) ==
                GR_R(0.0));
    teardown(&w);
}

/* ---- multiple scattering: radiative equilibrium ----
 * Water that absorbs nothing over a white (albedo 1) Lambertian floor,
 * under a constant sky L on the whole upper hemisphere, no sun: the sky is
 * a black body at radiance L, and nothing else emits or absorbs, so the
 * field in the water is in equilibrium, n^2 L in every direction at every
 * point (the isotropic field is a solution: scattering and the white floor
 * keep it isotropic, and at the surface T n^2 L from above plus R n^2 L
 * reflected from below, T + R = 1, give n^2 L again; and light leaks out
 * through the surface, so the solution is unique). Leaving the water it is
 * L again: the transmitted parts together are T(theta_v) L, exactly, for
 * any sigma_s, g and depth. An oracle for all of multiple scattering at
 * once: scattering to every order, floor bounces, Fresnel and total
 * internal reflection under the surface, and their bookkeeping against
 * the single-scattering parts. */
static void test_multiple_equilibrium(void **state)
{
    static const float gs[2] = {0.0f, 0.9f};
    static const double eq_views[3][3] = {{0.0, -1.0, 0.0}, {0.4, -1.0, 0.1}, {-1.2, -1.0, 0.5}};
    enum { KEYS = 16, SPP = 16384 };
    int gi = 0, v = 0, c = 0, k = 0;
    (void)state;
    for (gi = 0; gi < 2; gi++) {
        world w;
        open_sea(&w);
        w.s.sky.color = gr_v3(1.0f, 1.0f, 1.0f);
        w.s.sun.radiance = gr_v3(0.0f, 0.0f, 0.0f);
        w.s.water.sigma_a = gr_v3(0.0f, 0.0f, 0.0f);
        w.s.water.sigma_s = gr_v3(0.2f, 0.5f, 1.0f);
        w.s.water.g = gs[gi];
        w.s.water.depth = 2.0f;
        w.s.water.floor_albedo = gr_v3(1.0f, 1.0f, 1.0f);
        w.s.render.multiple = 1;
        setup(&w);
        for (v = 0; v < 3; v++) {
            double d[3], sum[3] = {0, 0, 0}, sum2[3] = {0, 0, 0}, single = 0;
            gr_vec3 df;
            unit(eq_views[v], d, &df);
            for (k = 0; k < KEYS; k++) {
                gr_tr_parts o;
                gr_transport_reference(&w.tr, &w.sky, gr_v3(0.0f, 0.0f, 0.0f), df, SPP,
                                       (uint64_t)(77 + k), NULL, NULL, &o);
                for (c = 0; c < 3; c++) {
                    double t = chan(o.floor_sky, c) + chan(o.scat_sky, c) + chan(o.multi, c);
                    assert_true(chan(o.floor_sun, c) == 0.0 && chan(o.scat_sun, c) == 0.0);
                    sum[c] += t;
                    sum2[c] += t * t;
                }
                single += chan(o.floor_sky, 1) + chan(o.scat_sky, 1);
            }
            for (c = 0; c < 3; c++) {
                double want = 1.0 - gr_test_fresnel(-d[1], 1.0, (double)w.s.water.ior);
                double m = sum[c] / KEYS, sd = sqrt(fmax(0.0, (sum2[c] - KEYS * m * m) / (KEYS - 1)));
                double se = sd / sqrt((double)KEYS);
                print_message("equilibrium, g %.1f, view %d, channel %d: transmitted %.5f, "
                              "T L %.5f (%+.2f%%, standard error %.2f%%; single scattering "
                              "alone %.3f)\n",
                              (double)gs[gi], v, c, m, want, 100.0 * (m - want) / want,
                              100.0 * se / want, single / KEYS);
                /* within 4 standard errors, and the error itself small */
                assert_true(fabs(m - want) <= 4.0 * se + 1e-4 * want);
                assert_true(se <= 0.015 * want);
            }
        }
        teardown(&w);
    }
}

/* The same equilibrium through the fast path's grid of orders
 * (ms_grid.c): T(theta_v) L for the transmitted parts together, the
 * single-scattering parts from the fields and the rest from the grid. No
 * Monte Carlo: the error is the solver's (the cells' Fresnel and phase
 * function averages, the read of the 25 views, and the geometric tail
 * after the orders gathered, which with no absorption falls slowly). */
static void test_fast_multiple_equilibrium(void **state)
{
    static const float gs[2] = {0.0f, 0.9f};
    static const double eq_views[3][3] = {{0.0, -1.0, 0.0}, {0.4, -1.0, 0.1}, {-1.2, -1.0, 0.5}};
    int gi = 0, v = 0, c = 0;
    (void)state;
    for (gi = 0; gi < 2; gi++) {
        world w;
        open_sea(&w);
        w.s.sky.color = gr_v3(1.0f, 1.0f, 1.0f);
        w.s.sun.radiance = gr_v3(0.0f, 0.0f, 0.0f);
        w.s.water.sigma_a = gr_v3(0.0f, 0.0f, 0.0f);
        w.s.water.sigma_s = gr_v3(0.2f, 0.5f, 1.0f);
        w.s.water.g = gs[gi];
        w.s.water.depth = 2.0f;
        w.s.water.floor_albedo = gr_v3(1.0f, 1.0f, 1.0f);
        w.s.render.multiple = 1;
        w.s.render.ms_grid[0] = w.s.render.ms_grid[1] = 4;
        w.s.render.ms_grid[2] = 5;
        w.s.render.ms_orders = 24;
        setup(&w);
        while (gr_transport_ms_points(&w.tr) > 0) {
            gr_transport_ms(&w.tr, &w.sky, 0, gr_transport_ms_points(&w.tr));
            gr_transport_ms_finish(&w.tr);
        }
        for (v = 0; v < 3; v++) {
            double d[3];
            gr_vec3 df;
            gr_tr_parts o;
            unit(eq_views[v], d, &df);
            gr_transport_pixel(&w.tr, gr_v3(0.0f, 0.0f, 0.0f), df, NULL, NULL, &o);
            for (c = 0; c < 3; c++) {
                double t = chan(o.floor_sky, c) + chan(o.scat_sky, c) + chan(o.multi, c);
                double want = 1.0 - gr_test_fresnel(-d[1], 1.0, (double)w.s.water.ior);
                print_message("fast equilibrium, g %.1f, view %d, channel %d: transmitted %.5f, "
                              "T L %.5f (%+.2f%%; multiple %.5f)\n",
                              (double)gs[gi], v, c, t, want, 100.0 * (t - want) / want,
                              chan(o.multi, c));
                /* measured +1.4 to +2.4 % (the cells' Fresnel and the sky's
                 * samples balance the surface to within that) */
                assert_true(fabs(t - want) <= 0.03 * want);
            }
        }
        teardown(&w);
    }
}

static void test_precompute_split_independent(void **state)
{
    world a, b;
    uint32_t n = 0, i = 0;
    size_t bytes = 0;
    gr_error err;
    (void)state;
    open_sea(&a);
    lit_everything(&a);
    box(&a, 1);
    world_copy(&b, &a);
    setup(&a);
    gr_test_transport_init(&b.tr, &b.mem, &b.s, &b.mesh);
    assert_int_equal(gr_transport_size(&b.s, &bytes, &err), GR_OK);
    n = gr_transport_points(&b.tr);
    /* in reverse, one point at a time */
    for (i = n; i-- > 0;) {
        gr_transport_precompute(&b.tr, i, i + 1);
    }
    assert_memory_equal(a.tr.floor_e, b.tr.floor_e,
                        sizeof(float) * 3u * 16u * (size_t)(a.tr.fnx * a.tr.fnz));
    assert_memory_equal(a.tr.vol_e, b.tr.vol_e,
                        sizeof(float) * 3u * 16u * (size_t)(a.tr.vnx * a.tr.vnz * a.tr.vny));
    assert_true(gr_transport_key(&a.tr) == gr_transport_key(&b.tr));
    b.s.water.depth = 19.0f;
    {
        gr_transport t2;
        assert_int_equal(gr_transport_init(&t2, &b.s, &b.mesh, NULL, b.mem, bytes, &err), GR_OK);
        assert_true(gr_transport_key(&a.tr) != gr_transport_key(&t2));
    }
    teardown(&a);
    teardown(&b);
}

/* Settings known to fail are named (docs/limits.md); the defaults and
 * enough depth levels are not. */
static void test_advise(void **state)
{
    gr_scene s;
    gr_error note;
    (void)state;
    gr_scene_default(&s);
    assert_int_equal(gr_transport_advise(&s, NULL, &note), 0);
    s.water.depth = 120.0f;
    s.render.volume_grid[2] = 2;
    assert_int_equal(gr_transport_advise(&s, NULL, &note), 1);
    assert_non_null(strstr(note.msg, "render.volume_grid: 2 depth levels over 120 m"));
    s.render.volume_grid[2] = 8;
    assert_int_equal(gr_transport_advise(&s, NULL, &note), 0);
    /* turbid water: 4.1 mean free paths a level, within the reference's
     * noise (tests/scenes/turbid-water) */
    gr_scene_default(&s);
    s.water.sigma_a = gr_v3(0.3f, 0.3f, 0.3f);
    s.water.sigma_s = gr_v3(1.5f, 1.5f, 1.5f);
    assert_int_equal(gr_transport_advise(&s, NULL, &note), 0);
    s.render.sun_grid = 1;
    assert_int_equal(gr_transport_advise(&s, NULL, &note), 1);
    assert_non_null(strstr(note.msg, "render.sun_visibility = grid"));
    s.render.method = GR_METHOD_REFERENCE;
    assert_int_equal(gr_transport_advise(&s, NULL, &note), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fast_matches_closed_form),
        cmocka_unit_test(test_reference_converges),
        cmocka_unit_test(test_reference_spread_falls),
        cmocka_unit_test(test_no_scattering_without_sigma_s),
        cmocka_unit_test(test_closed_box_is_dark),
        cmocka_unit_test(test_underwater_opening),
        cmocka_unit_test(test_walls_keep_light_out),
        cmocka_unit_test(test_sun_disc_penumbra),
        cmocka_unit_test(test_multiple_equilibrium),
        cmocka_unit_test(test_fast_multiple_equilibrium),
        cmocka_unit_test(test_advise),
        cmocka_unit_test(test_precompute_split_independent),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
