/*
 * test_blocks.c - render.transmission_tol: pixels between neighbours whose
 * transmitted light agrees take their mean instead of marching their own
 * ray (shader.c, "The transmitted light between neighbours").
 *
 * The oracle is every pixel's own march (gr_shader_pixel_parts, the same
 * camera rays). Checked, on the built-in grotto in bands of 16 rows:
 *  - a pixel's reflection, rock and sky are always its own, to the bit;
 *  - the pixels the rule marches (x = 0, 4, ... of a band's rows y0,
 *    y0 + 4, ...) are their own march, to the bit;
 *  - every other pixel is either its own march or, to the bit, the mean of
 *    a pair of pixels 1 or 2 away on either side, left and right or above
 *    and below in its band, and then those two agree within tol in every
 *    part and channel (checked here in double, independently of the
 *    library's test), and the three have one sun signature (the sun
 *    map's answers along their views);
 *  - the rule does take means (9 % of the water pixels at tol 0.05, 47 %
 *    at 0.2, at this small size) and its error is small: the relative
 *    RMSE of the transmitted light over the water pixels within tol / 10
 *    (measured: 0.02 % at tol 0.05, 0.06 % at 0.2);
 *  - tol 0: every pixel is its own march;
 *  - scratch NULL: the same.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "grotto/render.h"

#ifndef W
#define W 64
#endif
#ifndef H
#define H 40
#endif
/* (64 x 40: bands 0-15, 16-31 and a short one, 32-39) */

typedef struct rig {
    gr_scene s;
    gr_renderer r;
    unsigned char *raw;
    gr_shader_pixel own[W * H], blk[W * H];
    void *keep;
} rig;

/* sun: 0 the map (default), 1 the grid, 2 traced */
static rig *setup(double tol, int sun)
{
    rig *g = (rig *)calloc(1, sizeof *g);
    gr_renderer_desc d;
    gr_error err;
    size_t bytes = 0;
    int x = 0, y = 0, b = 0;
    assert_non_null(g);
    gr_scene_default(&g->s);
    g->s.image.width = W;
    g->s.image.height = H;
    g->s.render.floor_grid[0] = g->s.render.floor_grid[1] = 16;
    g->s.render.volume_grid[0] = g->s.render.volume_grid[1] = 16;
    g->s.render.volume_grid[2] = 4;
    g->s.render.rays = 96;
    g->s.render.steps = 16;
    g->s.render.ms_grid[0] = 8;
    g->s.render.ms_grid[1] = 16;
    g->s.render.ms_grid[2] = 6;
    g->s.render.ms_orders = 3;
    g->s.render.transmission_tol = (gr_real)tol;
    g->s.render.sun_map = (sun == 0);
    g->s.render.sun_grid = (sun == 1);
    memset(&d, 0, sizeof d);
    d.scene = &g->s;
    assert_int_equal(gr_renderer_size(&d, &bytes, &err), GR_OK);
    g->raw = (unsigned char *)malloc(bytes);
    assert_non_null(g->raw);
    if (gr_renderer_init(&g->r, &d, g->raw, bytes, &err) != GR_OK) {
        fail_msg("init: %s", err.msg);
    }
    gr_renderer_prepare(&g->r);
    g->keep = malloc(gr_shader_blocks_size(W));
    assert_non_null(g->keep);
    for (y = 0; y < H; y++) {
        for (x = 0; x < W; x++) {
            gr_shader_pixel_parts(&g->r.fl, x, y, &g->own[(y * W) + x]);
        }
    }
    for (b = 0; b < H; b += 16) {
        gr_shader_parts_rows(&g->r.fl, b, (b + 16 < H) ? b + 16 : H, &g->blk[b * W], g->keep);
    }
    return g;
}

static void teardown(rig *g)
{
    free(g->keep);
    free(g->raw);
    free(g);
}

static const gr_vec3 *tr_part(const gr_shader_pixel *p, int k)
{
    const gr_tr_parts *w = &p->w;
    const gr_vec3 *parts[6];
    parts[0] = &w->floor_sun;
    parts[1] = &w->floor_sky;
    parts[2] = &w->scat_sun;
    parts[3] = &w->scat_sky;
    parts[4] = &w->rock_below;
    parts[5] = &w->multi;
    return parts[k];
}

static double comp(const gr_vec3 *v, int c)
{
    return (double)((c == 0) ? v->x : ((c == 1) ? v->y : v->z));
}

static int same_v3(const gr_vec3 *a, const gr_vec3 *b)
{
    return memcmp(a, b, sizeof *a) == 0;
}

static int same_tr(const gr_shader_pixel *a, const gr_shader_pixel *b)
{
    int k = 0;
    for (k = 0; k < 6; k++) {
        if (!same_v3(tr_part(a, k), tr_part(b, k))) {
            return 0;
        }
    }
    return 1;
}

/* Whether o's transmitted parts are, to the bit, the library's mean of a
 * and b's (0.5 (a + b) in float). */
static int is_mean(const gr_shader_pixel *o, const gr_shader_pixel *a, const gr_shader_pixel *b)
{
    int k = 0;
    if (!a->water || !b->water) {
        return 0;
    }
    for (k = 0; k < 6; k++) {
        gr_vec3 m = gr_v3_scale(gr_v3_add(*tr_part(a, k), *tr_part(b, k)), 0.5f);
        if (!same_v3(&m, tr_part(o, k))) {
            return 0;
        }
    }
    return 1;
}

/* a and b agree within tol: every part within tol times the mean of their
 * transmitted light, per channel (in double). */
static int agree(const gr_shader_pixel *a, const gr_shader_pixel *b, double tol)
{
    int c = 0, k = 0;
    for (c = 0; c < 3; c++) {
        double ta = 0.0, tb = 0.0, lim = 0.0;
        for (k = 0; k < 6; k++) {
            ta += comp(tr_part(a, k), c);
            tb += comp(tr_part(b, k), c);
        }
        lim = tol * 0.5 * (ta + tb) * (1.0 + 1e-5) + 1e-30; /* float rounding of the sums */
        for (k = 0; k < 6; k++) {
            double d = comp(tr_part(a, k), c) - comp(tr_part(b, k), c);
            if ((d < 0 ? -d : d) > lim) {
                return 0;
            }
        }
    }
    return 1;
}

static void check_rule(double tol, double min_means, int sun)
{
    rig *g = setup(tol, sun);
    int x = 0, y = 0, means = 0, water = 0;
    double num = 0.0, den = 0.0;
    for (y = 0; y < H; y++) {
        for (x = 0; x < W; x++) {
            const gr_shader_pixel *o = &g->blk[(y * W) + x], *m = &g->own[(y * W) + x];
            int c = 0;
            assert_true(same_v3(&o->w.refl, &m->w.refl));
            assert_true(same_v3(&o->rock, &m->rock));
            assert_true(same_v3(&o->other, &m->other));
            assert_int_equal(o->water, m->water);
            if (!m->water) {
                continue;
            }
            water++;
            if ((y % 16) % 4 == 0 && x % 4 == 0) {
                if (!same_tr(o, m)) {
                    fail_msg("pixel (%d, %d): a marched pixel is not its own march", x, y);
                }
            } else if (!same_tr(o, m)) {
                /* the mean of a pair 1 or 2 apart, left-right or up-down,
                 * in the same band, that agree */
                int found = 0, h = 0, v = 0;
                for (v = 0; v < 2 && !found; v++) {
                    for (h = 1; h <= 2 && !found; h++) {
                        const gr_shader_pixel *l = NULL, *r = NULL;
                        if (v == 0 && x - h >= 0 && x + h < W) {
                            l = &g->blk[(y * W) + x - h];
                            r = &g->blk[(y * W) + x + h];
                        } else if (v == 1 && (y - h) / 16 == y / 16 && y - h >= 0 && (y + h) / 16 == y / 16 &&
                                   y + h < H) {
                            l = &g->blk[((y - h) * W) + x];
                            r = &g->blk[((y + h) * W) + x];
                        }
                        if (l != NULL && is_mean(o, l, r)) {
                            if (!agree(l, r, tol) || l->sig != o->sig || r->sig != o->sig) {
                                fail_msg("pixel (%d, %d): a mean of neighbours that do not agree "
                                         "within %g or see the sun elsewhere",
                                         x, y, tol);
                            }
                            found = 1;
                        }
                    }
                }
                if (!found) {
                    fail_msg("pixel (%d, %d): neither its own march nor a neighbour pair's mean", x, y);
                }
                means++;
            }
            for (c = 0; c < 6; c++) {
                gr_vec3 d = gr_v3_sub(*tr_part(o, c), *tr_part(m, c));
                num += ((double)d.x * (double)d.x) + ((double)d.y * (double)d.y) + ((double)d.z * (double)d.z);
            }
            {
                gr_vec3 t = gr_v3_add(gr_v3_add(m->w.floor_sun, m->w.floor_sky),
                                      gr_v3_add(gr_v3_add(m->w.scat_sun, m->w.scat_sky),
                                                gr_v3_add(m->w.rock_below, m->w.multi)));
                den += ((double)t.x * (double)t.x) + ((double)t.y * (double)t.y) + ((double)t.z * (double)t.z);
            }
        }
    }
    print_message("tol %g, sun %s: %d of %d water pixels took a mean, relative RMSE %.5f\n", tol,
                  (sun == 0) ? "map" : ((sun == 1) ? "grid" : "traced"), means,
                  water, (den > 0.0) ? gr_sqrt(num / den) : 0.0);
    assert_true(water > W * H / 4);
    if (tol > 0.0) {
        assert_true((double)means >= min_means * (double)water);
        assert_true(num <= den * (tol / 10.0) * (tol / 10.0));
    } else {
        assert_int_equal(means, 0);
    }
    teardown(g);
}

static void test_rule_005(void **state)
{
    (void)state;
    check_rule(0.05, 0.05, 0); /* 9 % at this size: neighbours 10x farther apart than at 640 x 480 */
}

static void test_rule_02(void **state)
{
    (void)state;
    check_rule(0.2, 0.4, 0);
}

static void test_tol_zero(void **state)
{
    (void)state;
    check_rule(0.0, 0.0, 0);
}

/* Without the map the signature is traced: the rule holds there too.
 * (The failure that made the grid traced, a one-pixel shadow line
 * averaged away, is paper.ini's at 160 x 120, not this scene's: bench
 * pareto's "sun visibility grid" row shows it.) */
static void test_rule_sun_grid(void **state)
{
    (void)state;
    check_rule(0.1, 0.2, 1);
}

static void test_rule_sun_traced(void **state)
{
    (void)state;
    check_rule(0.1, 0.2, 2);
}

static void test_no_scratch(void **state)
{
    rig *g = setup(0.05, 0);
    int b = 0;
    (void)state;
    for (b = 0; b < H; b += 16) {
        gr_shader_parts_rows(&g->r.fl, b, (b + 16 < H) ? b + 16 : H, &g->blk[b * W], NULL);
    }
    assert_memory_equal(g->blk, g->own, sizeof g->own);
    teardown(g);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rule_005),
        cmocka_unit_test(test_rule_02),
        cmocka_unit_test(test_tol_zero),
        cmocka_unit_test(test_rule_sun_grid),
        cmocka_unit_test(test_rule_sun_traced),
        cmocka_unit_test(test_no_scratch),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
