/*
 * test_fixed.c - the integer per-frame path (grotto/fixed.h) against its
 * oracles: the integer functions against libm in double; the integer BVH
 * against the float exhaustive loop (the BVH's own oracle) on the built-in
 * cave; a frame against the float build's frame of the same renderer
 * (camera rays, so both see the same geometry): the 8-bit PSNR at least
 * 40 dB (issue 19) for the built-in grotto and the board's scene, every
 * part of the linear output within a stated relative error; and the
 * settings it does not render refused with a reason.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <math.h>
#include <stdio.h>

#include <cmocka.h>

#include "../../src/fixed/fx_int.h"
#include "grotto/geom.h"

static void test_math(void **state)
{
    int i = 0;
    (void)state;
    for (i = 0; i <= 20000; i++) {
        int32_t x = (int32_t)((int64_t)i * 20 * FX_ONE / 20000);
        double want = exp(-(double)x / 65536.0) * 1073741824.0;
        double got = (double)gr__fx_exp_neg(x);
        /* 9e-7 relative from the table, a few units from the roundings */
        assert_true(fabs(got - want) <= 4.0 + (2e-6 * want));
    }
    for (i = -10 * 64; i < 14 * 64; i++) {
        int32_t x = i * (FX_ONE / 64);
        double want = exp2((double)x / 65536.0) * 65536.0;
        double got = (double)gr__fx_exp2(x);
        assert_true(fabs(got - want) <= 1.0 + (2e-6 * want));
    }
    for (i = 1; i < 100000; i += 7) {
        uint64_t v = (uint64_t)i * (uint64_t)i * 977u + 13u;
        double want = log2((double)v / 1048576.0) * 65536.0;
        assert_true(fabs((double)gr__fx_log2(v, 20) - want) <= 2.0);
    }
    {
        uint64_t v = 1;
        for (i = 0; i < 64; i++, v = (v * 3u) + (uint64_t)i) {
            uint64_t r = gr__fx_isqrt64(v);
            assert_true(r * r <= v);
            assert_true((r + 1) * (r + 1) > v || r == 0xffffffffu);
        }
    }
    for (i = 1; i < 5000; i++) {
        int64_t num = ((int64_t)i * 7919) - 20000000, den = ((int64_t)i * 104729) + 3;
        double want = (double)num / (double)den * 65536.0;
        assert_true(fabs((double)gr__fx_div(num, den) - want) <= 1.0);
    }
}

/* A renderer of the built-in grotto on small grids, prepared. */
typedef struct rend {
    gr_scene s;
    gr_renderer r;
    void *mem;
    gr_image img;
    gr_fx fx;
    void *fmem;
} rend;

/* board: 0 the built-in grotto (sun map), 1 the board's scene (sun
 * traced), 2 the cliff seen from outside (demos/outside.ini) through the
 * rasterizer, 3 the built-in grotto with Gerstner waves at t = 2 s. */
static void setup(rend *rd, int w, int h, int board, gr_aov aov)
{
    gr_renderer_desc d;
    gr_error err;
    size_t bytes = 0;
    memset(&d, 0, sizeof d);
    gr_scene_default(&rd->s);
    rd->s.render.multiple = 0; /* the integer frame is single scattering */
    /* The walls' former stand-in for the glow: without it (and without
     * the glow, which the integer frame lacks) this view is exposed at
     * 18.6 stops, so dark that the integer radiance's quantum moves the
     * automatic exposure by 0.06 stops. */
    rd->s.cave.ambient = gr_v3(0.04f, 0.09f, 0.15f);
    rd->s.image.width = w;
    rd->s.image.height = h;
    rd->s.render.floor_grid[0] = rd->s.render.floor_grid[1] = 16;
    rd->s.render.volume_grid[0] = rd->s.render.volume_grid[1] = 16;
    rd->s.render.volume_grid[2] = 2;
    rd->s.render.rays = 48;
    rd->s.render.steps = 8;
    if (board == 1) {
        rd->s.render.sun_map = 0; /* demos/board.ini: the sun traced */
    }
    if (board == 2) {
        rd->s.camera.position = gr_v3(10.0f, 1.5f, 40.0f);
        rd->s.camera.look_at = gr_v3(0.0f, 5.0f, 0.0f);
        rd->s.camera.vfov = 60.0f;
    }
    if (board == 3) {
        rd->s.waves.model = GR_WAVES_GERSTNER;
    }
    d.scene = &rd->s;
    d.primary = (board == 2) ? GR_PRIMARY_RASTER : GR_PRIMARY_RAYCAST;
    d.aov = aov;
    assert_int_equal(gr_renderer_size(&d, &bytes, &err), GR_OK);
    rd->mem = malloc(bytes);
    assert_non_null(rd->mem);
    rd->img.width = w;
    rd->img.height = h;
    rd->img.rgb = (float *)malloc(sizeof(float) * 3u * (size_t)w * (size_t)h);
    assert_non_null(rd->img.rgb);
    if (gr_renderer_init(&rd->r, &d, rd->mem, bytes, &err) != GR_OK ||
        gr_renderer_frame(&rd->r, (board == 3) ? 2.0 : 0.0, &rd->img, &err) != GR_OK) {
        fail_msg("float render: %s", err.msg);
    }
    assert_int_equal(gr_fx_size(&rd->r, &bytes, &err), GR_OK);
    rd->fmem = malloc(bytes);
    assert_non_null(rd->fmem);
    if (gr_fx_init(&rd->fx, &rd->r, 5.5f, GR_TONE_CLAMP, rd->fmem, bytes, &err) != GR_OK) {
        fail_msg("fixed init: %s", err.msg);
    }
    gr_fx_set_time(&rd->fx, (board == 3) ? 2 * FX_ONE : 0);
}

static void teardown(rend *rd)
{
    free(rd->mem);
    free(rd->img.rgb);
    free(rd->fmem);
}

/* The integer BVH against the float exhaustive loop: rays from the camera
 * and from points under the water in every direction. */
static void test_bvh(void **state)
{
    rend rd;
    int i = 0, agree = 0, n = 4000, tbad = 0;
    (void)state;
    setup(&rd, 8, 6, 0, GR_AOV_BEAUTY);
    for (i = 0; i < n; i++) {
        gr_ray fr;
        gr_hit fh;
        fx_ray xr;
        fx_hit xh;
        int32_t o[3], dd[3];
        uint64_t h = gr_hash64((uint64_t)i + 77u);
        double u = (double)gr_hash_unit(h), v = (double)gr_hash_unit(gr_hash64(h)), z = 0, ph = 0;
        int a = 0, b = 0;
        z = (2.0 * u) - 1.0;
        ph = 6.283185307179586 * v;
        fr.org = (i & 1) ? rd.r.fl.cam.pos : gr_v3(0.0f, -3.0f, -10.0f);
        fr.dir = gr_v3((float)(sqrt(1.0 - z * z) * cos(ph)), (float)z, (float)(sqrt(1.0 - z * z) * sin(ph)));
        fr.tmin = 0.0f;
        fr.tmax = 1e30f;
        o[0] = (int32_t)lrint((double)fr.org.x * 65536.0);
        o[1] = (int32_t)lrint((double)fr.org.y * 65536.0);
        o[2] = (int32_t)lrint((double)fr.org.z * 65536.0);
        dd[0] = (int32_t)lrint((double)fr.dir.x * 65536.0);
        dd[1] = (int32_t)lrint((double)fr.dir.y * 65536.0);
        dd[2] = (int32_t)lrint((double)fr.dir.z * 65536.0);
        gr__fx_ray(&xr, o, dd, FX_FAR);
        a = gr_mesh_intersect(&rd.r.mesh, &fr, &fh);
        b = gr__fx_closest(&rd.fx.bvh, &xr, &xh);
        if (a == b && (!a || xh.prim == fh.prim)) {
            agree++;
        }
        if (a && b && fabs((double)xh.t / 65536.0 - (double)fh.t) > 2e-3 * (1.0 + (double)fh.t)) {
            tbad++;
        }
    }
    /* Rays grazing an edge may meet the neighbour after rounding: at most
     * 1 in 200 of these rays (about 1 in 2000 measured). */
    assert_true(agree >= n - (n / 200));
    assert_true(tbad <= n / 200);
    teardown(&rd);
}

/* PSNR of the 8-bit outputs (the float tone map of the float image, the
 * integer one of the integer image) and the relative L1 error of a part. */
static void compare(rend *rd, double *psnr, double *rel)
{
    size_t n = 3u * (size_t)rd->img.width * (size_t)rd->img.height, i = 0;
    uint32_t *rad = (uint32_t *)malloc(4u * n);
    uint8_t *a = (uint8_t *)malloc(n), *b = (uint8_t *)malloc(n);
    double se = 0.0, sf = 0.0, sd = 0.0;
    assert_non_null(rad);
    assert_non_null(a);
    assert_non_null(b);
    {
        void *scratch = malloc(gr_fx_scratch_bytes(&rd->fx));
        assert_non_null(scratch);
        gr_fx_rows(&rd->fx, 0, rd->img.height, rad, scratch);
        free(scratch);
    }
    gr_fx_tonemap(&rd->fx, rad, n, b);
    gr_image_to_srgb8_tone(&rd->img, 5.5f, GR_TONE_CLAMP, a);
    for (i = 0; i < n; i++) {
        double d = (double)a[i] - (double)b[i];
        se += d * d;
        sf += (double)rd->img.rgb[i];
        sd += fabs(ldexp((double)rad[i], -rd->fx.rs) - (double)rd->img.rgb[i]);
    }
    *psnr = (se > 0.0) ? 10.0 * log10(255.0 * 255.0 * (double)n / se) : 99.0;
    *rel = (sf > 0.0) ? sd / sf : 0.0;
    free(rad);
    free(a);
    free(b);
}

static void test_frame_psnr(void **state)
{
    int board = 0;
    (void)state;
    for (board = 0; board < 4; board++) {
        rend rd;
        double psnr = 0.0, rel = 0.0;
        setup(&rd, 96, 72, board, GR_AOV_BEAUTY);
        compare(&rd, &psnr, &rel);
        static const char *const what[4] = {"built-in grotto (sun map)",
                                            "the board's scene (sun traced)",
                                            "the cliff (rasterizer)", "Gerstner waves at t = 2 s"};
        if (psnr >= 99.0) {
            print_message("fixed vs float, %s: the same 8-bit image, linear relative L1 %.2e\n",
                          what[board], rel);
        } else {
            print_message("fixed vs float, %s: PSNR %.1f dB, linear relative L1 %.2e\n",
                          what[board], psnr, rel);
        }
        assert_true(psnr >= 40.0);
        teardown(&rd);
    }
}

/* Each part's linear output within 2 % (relative L1 over the image;
 * docs/fixed.md has the measured figures: 1e-3 to 1e-2). */
static void test_parts(void **state)
{
    static const gr_aov parts[] = {GR_AOV_REFLECTION, GR_AOV_FLOOR_SUN,  GR_AOV_FLOOR_SKY,
                                   GR_AOV_SCATTER_SUN, GR_AOV_SCATTER_SKY, GR_AOV_ROCK};
    size_t i = 0;
    (void)state;
    for (i = 0; i < sizeof parts / sizeof parts[0]; i++) {
        rend rd;
        double psnr = 0.0, rel = 0.0;
        setup(&rd, 48, 36, 0, parts[i]);
        compare(&rd, &psnr, &rel);
        print_message("fixed vs float, %s: linear relative L1 %.2e\n", gr_aov_name(parts[i]), rel);
        assert_true(rel < 0.02);
        teardown(&rd);
    }
}

/* The rasterizer against camera rays, both in integers: the same pixels
 * but for samples within rounding of an edge (none here); and the float
 * rasterizer's frame within 40 dB. */
static void test_raster(void **state)
{
    rend rd;
    size_t n = 3u * 64u * 48u, i = 0, diff = 0;
    uint32_t *a = (uint32_t *)malloc(4u * n), *b = (uint32_t *)malloc(4u * n);
    void *scratch = NULL;
    double psnr = 0.0, rel = 0.0;
    (void)state;
    assert_non_null(a);
    assert_non_null(b);
    setup(&rd, 64, 48, 2, GR_AOV_BEAUTY);
    assert_int_equal(rd.fx.raster, 1);
    scratch = malloc(gr_fx_scratch_bytes(&rd.fx));
    assert_non_null(scratch);
    gr_fx_rows(&rd.fx, 0, 48, a, scratch);
    rd.fx.raster = 0;
    gr_fx_rows(&rd.fx, 0, 48, b, scratch);
    for (i = 0; i < n; i++) {
        diff += a[i] != b[i];
    }
    print_message("fixed rasterizer vs fixed camera rays: %zu of %zu values differ\n", diff, n);
    assert_true(diff <= n / 1000);
    rd.fx.raster = 1;
    compare(&rd, &psnr, &rel);
    print_message("fixed rasterizer vs float rasterizer, the cliff: %s\n",
                  (psnr >= 99.0) ? "the same 8-bit image" : "PSNR below 99 dB");
    assert_true(psnr >= 40.0);
    free(scratch);
    free(a);
    free(b);
    teardown(&rd);
}

/* The automatic exposure in integers against the float one. */
static void test_auto_exposure(void **state)
{
    rend rd;
    float stops = 0.0f;
    uint32_t *rad = NULL;
    (void)state;
    setup(&rd, 48, 36, 0, GR_AOV_BEAUTY);
    rad = (uint32_t *)malloc(4u * 3u * 48u * 36u);
    assert_non_null(rad);
    {
        void *scratch = malloc(gr_fx_scratch_bytes(&rd.fx));
        assert_non_null(scratch);
        gr_fx_rows(&rd.fx, 0, 36, rad, scratch);
        free(scratch);
    }
    (void)gr_image_auto_exposure(&rd.img, &stops);
    assert_true(fabs((double)gr_fx_auto_stops(&rd.fx, rad, 48u * 36u) / 65536.0 - (double)stops) < 0.02);
    free(rad);
    teardown(&rd);
}

static void test_refused(void **state)
{
    gr_renderer_desc d;
    gr_scene s;
    gr_renderer r;
    gr_error err;
    size_t bytes = 0;
    void *mem = NULL;
    (void)state;
    memset(&d, 0, sizeof d);
    gr_scene_default(&s);
    s.render.multiple = 0;
    s.image.width = 8;
    s.image.height = 6;
    s.render.method = GR_METHOD_REFERENCE;
    d.scene = &s;
    assert_int_equal(gr_renderer_size(&d, &bytes, &err), GR_OK);
    mem = malloc(bytes);
    assert_non_null(mem);
    assert_int_equal(gr_renderer_init(&r, &d, mem, bytes, &err), GR_OK);
    assert_int_equal(gr_fx_size(&r, &bytes, &err), GR_EINVAL); /* not prepared */
    gr_renderer_prepare(&r);
    assert_int_equal(gr_fx_size(&r, &bytes, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "reference"));
    free(mem);
    /* the spectral ocean */
    s.render.method = GR_METHOD_FIRST_LIGHT;
    s.waves.model = GR_WAVES_SPECTRUM;
    assert_int_equal(gr_renderer_size(&d, &bytes, &err), GR_OK);
    mem = malloc(bytes);
    assert_non_null(mem);
    assert_int_equal(gr_renderer_init(&r, &d, mem, bytes, &err), GR_OK);
    gr_renderer_prepare(&r);
    assert_int_equal(gr_fx_size(&r, &bytes, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "spectrum"));
    free(mem);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_math),       cmocka_unit_test(test_bvh),
        cmocka_unit_test(test_frame_psnr), cmocka_unit_test(test_parts),
        cmocka_unit_test(test_raster),     cmocka_unit_test(test_auto_exposure),
        cmocka_unit_test(test_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
