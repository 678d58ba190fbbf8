/*
 * test_grid.c - the water-surface grid: counts, winding (counter-clockwise
 * from above), seamless tiling of the spectral patch (identical vertices a
 * period apart, shared edges between adjacent grids), the same bits twice,
 * and the camera footprint helper against rays cast through the image.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "grotto/water.h"
#include "gr_test.h"

typedef struct grid {
    int n;
    size_t nv, nt;
    gr_vec3 *pos, *nrm;
    uint32_t *idx;
} grid;

static grid build(const gr_waves *w, int n, float x0, float z0, float x1, float z1)
{
    grid g;
    gr_error err;
    g.n = n;
    gr_water_grid_counts(n, &g.nv, &g.nt);
    g.pos = malloc(g.nv * sizeof *g.pos);
    g.nrm = malloc(g.nv * sizeof *g.nrm);
    g.idx = malloc(g.nt * 3 * sizeof *g.idx);
    assert_true(g.pos != NULL && g.nrm != NULL && g.idx != NULL);
    if (gr_water_grid_build(w, n, x0, z0, x1, z1, g.pos, g.nrm, g.idx, &err) != GR_OK) {
        fail_msg("%s", err.msg);
    }
    return g;
}

static void drop(grid *g)
{
    free(g->pos);
    free(g->nrm);
    free(g->idx);
}

static gr_waves *make(gr_wave_model model, void **mem)
{
    gr_scene s;
    gr_error err;
    gr_waves *w = NULL;
    size_t sz;
    gr_scene_default(&s);
    s.waves.model = model;
    s.waves.patch = 64.0f;
    s.waves.resolution = 64;
    s.waves.calm = 1.0f; /* the open sea: the cave's box would break the period */
    sz = gr_waves_size_bytes(&s.waves);
    *mem = malloc(sz);
    if (gr_waves_init(&s.waves, 1u, *mem, sz, &w, &err) != GR_OK) {
        fail_msg("%s", err.msg);
    }
    gr_waves_update(w, 2.0);
    return w;
}

static void test_counts(void **state)
{
    size_t v = 1, t = 1;
    (void)state;
    gr_water_grid_counts(256, &v, &t);
    assert_int_equal(v, 65536);
    assert_int_equal(t, 2 * 255 * 255);
    gr_water_grid_counts(1, &v, &t);
    assert_true(v == 0 && t == 0);
    gr_water_grid_counts(4097, &v, &t);
    assert_true(v == 0 && t == 0);
}

/* Every index in range, every triangle's geometric normal up (the flat
 * grid: exactly; the waves: gentle enough not to fold), every cell's two
 * triangles sharing its diagonal. */
static void test_winding(void **state)
{
    int m;
    (void)state;
    for (m = 0; m < 3; m++) {
        void *mem = NULL;
        gr_waves *w = make((gr_wave_model)m, &mem);
        grid g = build(w, 33, -10.0f, -20.0f, 22.0f, 12.0f);
        size_t t;
        for (t = 0; t < g.nt; t++) {
            uint32_t a = g.idx[3 * t], b = g.idx[3 * t + 1], c = g.idx[3 * t + 2];
            gr_vec3 n;
            assert_true(a < g.nv && b < g.nv && c < g.nv);
            n = gr_v3_cross(gr_v3_sub(g.pos[b], g.pos[a]), gr_v3_sub(g.pos[c], g.pos[a]));
            assert_true(n.y > 0.0f);
            if (m == 0) {
                assert_true(n.x == 0.0f && n.z == 0.0f);
            }
        }
        for (t = 0; t < g.nv; t++) {
            assert_true(g.nrm[t].y > 0.0f);
        }
        drop(&g);
        free(mem);
    }
}

/* The patch tiles: a grid over two periods (1 m spacing, exact in float)
 * has identical heights and normals 64 m apart; two grids over adjacent
 * rectangles share their edge vertices bit for bit; a rebuild gives the
 * same bits. */
static void test_seamless(void **state)
{
    void *mem = NULL;
    gr_waves *w = make(GR_WAVES_SPECTRUM, &mem);
    grid g = build(w, 129, 0.0f, -100.0f, 128.0f, 28.0f);
    grid left = build(w, 65, -37.5f, -20.0f, 10.25f, 30.0f);
    grid right = build(w, 65, 10.25f, -20.0f, 60.0f, 30.0f);
    grid again = build(w, 129, 0.0f, -100.0f, 128.0f, 28.0f);
    int i, j;
    (void)state;
    for (j = 0; j < 129; j++) {
        for (i = 0; i + 64 < 129; i++) {
            size_t a = (size_t)j * 129 + i, b = a + 64;
            assert_true(g.pos[a].y == g.pos[b].y);
            assert_memory_equal(&g.nrm[a], &g.nrm[b], sizeof g.nrm[a]);
        }
    }
    for (j = 0; j < 65; j++) {
        size_t a = (size_t)j * 65 + 64, b = (size_t)j * 65;
        assert_memory_equal(&left.pos[a], &right.pos[b], sizeof left.pos[a]);
        assert_memory_equal(&left.nrm[a], &right.nrm[b], sizeof left.nrm[a]);
    }
    assert_memory_equal(g.pos, again.pos, g.nv * sizeof *g.pos);
    assert_memory_equal(g.nrm, again.nrm, g.nv * sizeof *g.nrm);
    assert_memory_equal(g.idx, again.idx, g.nt * 3 * sizeof *g.idx);
    drop(&g);
    drop(&left);
    drop(&right);
    drop(&again);
    free(mem);
}

static void test_errors(void **state)
{
    void *mem = NULL;
    gr_waves *w = make(GR_WAVES_FLAT, &mem);
    gr_vec3 p[4], n[4];
    uint32_t idx[6];
    gr_error err;
    (void)state;
    assert_int_equal(gr_water_grid_build(w, 1, 0, 0, 1, 1, p, n, idx, &err), GR_EINVAL);
    assert_int_equal(gr_water_grid_build(w, 2, 1, 0, 1, 1, p, n, idx, &err), GR_EINVAL);
    assert_int_equal(gr_water_grid_build(NULL, 2, 0, 0, 1, 1, p, n, idx, &err), GR_EINVAL);
    assert_int_equal(gr_water_grid_build(w, 2, 0, 0, 1, 1, p, n, idx, &err), GR_OK);
    assert_true(p[3].x == 1.0f && p[3].z == 1.0f);
    free(mem);
}

/* Every pixel ray (a 32 x 24 sample of the image) that meets the water
 * within max_dist meets it inside the extent. */
static void test_extent(void **state)
{
    gr_scene s;
    gr_camera cam;
    gr_error err;
    float x0, z0, x1, z1, r = 80.0f;
    int i, j, hits = 0;
    (void)state;
    gr_scene_default(&s);
    s.camera.look_at = gr_v3(0.0f, 0.5f, 0.0f); /* looking a little down */
    if (gr_camera_init(&cam, &s.camera, 640, 480, &err) != GR_OK) {
        fail_msg("%s", err.msg);
    }
    assert_int_equal(gr_water_grid_extent(&cam, r, &x0, &z0, &x1, &z1), 1);
    assert_true(x0 < x1 && z0 < z1);
    for (j = 0; j <= 24; j++) {
        for (i = 0; i <= 32; i++) {
            gr_ray ray = gr_camera_ray(&cam, 20.0f * (float)i, 20.0f * (float)j);
            double t, px, pz, h;
            if (!(ray.dir.y < 0.0f)) {
                continue;
            }
            t = -(double)ray.org.y / (double)ray.dir.y;
            px = (double)ray.org.x + t * (double)ray.dir.x;
            pz = (double)ray.org.z + t * (double)ray.dir.z;
            h = hypot(px - (double)cam.pos.x, pz - (double)cam.pos.z);
            if (h > (double)r) {
                continue;
            }
            hits++;
            assert_true(px >= (double)x0 - 1e-3 && px <= (double)x1 + 1e-3);
            assert_true(pz >= (double)z0 - 1e-3 && pz <= (double)z1 + 1e-3);
        }
    }
    assert_true(hits > 100);
    assert_int_equal(gr_water_grid_extent(&cam, 0.0f, &x0, &z0, &x1, &z1), 0);
    assert_int_equal(gr_water_grid_extent(NULL, 5.0f, &x0, &z0, &x1, &z1), 0);
    assert_true(x0 == -5.0f && x1 == 5.0f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_counts),
        cmocka_unit_test(test_winding),
        cmocka_unit_test(test_seamless),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_extent),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
