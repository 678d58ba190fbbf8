/*
 * test_water_light.c - the light the water sends up onto the rock above it
 * (gr_shader_prepare_water_range), on a square plate 2 m above the open
 * sea, facing down:
 *  - with the sun off, its vertices' precomputed irradiance must equal an
 *    independent Monte Carlo estimate of the same integral, E = integral
 *    over the lower hemisphere of L(d) cos, L(d) what a camera ray along d
 *    sees (gr_shader_radiance: the water's R L_R + T L_T), from 16384
 *    plain random rays (not the precompute's stratified 256), over the
 *    four vertices (10 %: about three times the precompute's own scatter
 *    of that mean);
 *  - the sun's mirror image, under a black sky over water that absorbs all
 *    the transmitted light: E = R(sin e) E_sun sin e exactly (the Fresnel
 *    reflectance derived here in double), to float rounding;
 *  - nothing without a transport, nothing on the side facing the sky.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "grotto/render.h"

static gr_vec3 plate_v[4];
static uint32_t plate_i[6] = {0, 1, 2, 0, 2, 3};

static void plate_scene(gr_scene *s, gr_mesh *m, int method)
{
    gr_scene_default(s);
    s->cave.builtin = 0;
    strcpy(s->cave.obj, "plate.obj");
    s->image.width = 8;
    s->image.height = 6;
    s->render.method = method;
    s->render.floor_grid[0] = s->render.floor_grid[1] = 8;
    s->render.volume_grid[0] = s->render.volume_grid[1] = 8;
    s->render.volume_grid[2] = 2;
    s->render.rays = 3072; /* the paper's M: 256 rays for the water's light */
    s->render.steps = 16;
    s->waves.grid = 8;
    s->cave.ambient = gr_v3(0.0f, 0.0f, 0.0f); /* the stand-in would light the plate's image */
    /* 1 m square at y = 2, wound so that its normal points down */
    plate_v[0] = gr_v3(-0.5f, 2.0f, -0.5f);
    plate_v[1] = gr_v3(0.5f, 2.0f, -0.5f);
    plate_v[2] = gr_v3(0.5f, 2.0f, 0.5f);
    plate_v[3] = gr_v3(-0.5f, 2.0f, 0.5f);
    m->verts = plate_v;
    m->idx = plate_i;
    m->n_verts = 4;
    m->n_tris = 2;
}

static unsigned char *setup(gr_renderer *r, gr_scene *s, gr_mesh *m)
{
    gr_renderer_desc d;
    gr_error err;
    size_t bytes = 0;
    unsigned char *mem = NULL;
    memset(&d, 0, sizeof d);
    d.scene = s;
    d.mesh = m;
    assert_int_equal(gr_renderer_size(&d, &bytes, &err), GR_OK);
    mem = (unsigned char *)malloc(bytes);
    assert_non_null(mem);
    if (gr_renderer_init(r, &d, mem, bytes, &err) != GR_OK) {
        fail_msg("init: %s", err.msg);
    }
    gr_renderer_prepare(r);
    return mem;
}

/* xorshift64*: the test's own random numbers, unrelated to grotto's. */
static uint64_t rng = 0x9e3779b97f4a7c15ULL;
static double uniform(void)
{
    rng ^= rng >> 12;
    rng ^= rng << 25;
    rng ^= rng >> 27;
    return (double)((rng * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
}

static void test_matches_integral(void **state)
{
    static gr_renderer r;
    gr_scene s;
    gr_mesh m;
    unsigned char *mem = NULL;
    gr_shader one;
    int v = 0, c = 0;
    (void)state;
    plate_scene(&s, &m, GR_METHOD_FAST);
    s.sun.radiance = gr_v3(0.0f, 0.0f, 0.0f); /* the sky alone: no glint to miss */
    mem = setup(&r, &s, &m);
    assert_non_null(r.fl.waterlight);
    one = r.fl;
    one.waterlight = NULL; /* the one bounce the precompute takes */
    /* The four vertices see nearly the same water; their mean against the
     * integral's. The precompute's 256 stratified rays scatter single
     * vertices by about 6 % (measured: 0.147-0.166 around 0.157), so their
     * mean by about 3 %: 10 % is about three of those. */
    for (c = 0; c < 3; c++) {
        double pre = 0.0, want = 0.0;
        for (v = 0; v < 4; v++) {
            int side = (r.fl.normals[v].y < 0.0f) ? 0 : 1;
            const int n = 16384;
            double sum = 0.0;
            gr_vec3 org = gr_v3(plate_v[v].x, plate_v[v].y - 1e-3f, plate_v[v].z);
            int i = 0;
            for (i = 0; i < n; i++) {
                /* cosine-distributed about -y: pdf cos / pi, so E = pi mean(L) */
                double u1 = uniform(), u2 = uniform();
                double rr = sqrt(u1), phi = 2.0 * 3.14159265358979 * u2;
                gr_ray ray;
                gr_vec3 l;
                ray.org = org;
                ray.dir = gr_v3((float)(rr * cos(phi)), (float)-sqrt(1.0 - u1),
                                (float)(rr * sin(phi)));
                ray.tmin = 0.0f;
                ray.tmax = 1e30f;
                l = gr_shader_radiance(&one, &ray);
                sum += (double)((c == 0) ? l.x : (c == 1) ? l.y : l.z);
            }
            want += 3.14159265358979 * sum / n / 4.0;
            pre += (double)r.fl.waterlight[(6 * v) + (3 * side) + c] / 4.0;
            /* the side facing the sky sees no water */
            assert_true(r.fl.waterlight[(6 * v) + (3 * (1 - side)) + c] == 0.0f);
        }
        if (!(want > 0.0) || fabs(pre - want) > 0.1 * want) {
            fail_msg("channel %d: precomputed %.6g, the integral %.6g", c, pre, want);
        }
    }
    free(mem);
}

/* Unpolarised Fresnel reflectance from air into a medium of index eta at
 * incidence cosine ci, in double. */
static double fresnel(double ci, double eta)
{
    double si2 = 1.0 - ci * ci, ct = sqrt(1.0 - si2 / (eta * eta));
    double rs = (ci - eta * ct) / (ci + eta * ct), rp = (eta * ci - ct) / (eta * ci + ct);
    return 0.5 * (rs * rs + rp * rp);
}

static void test_sun_glint(void **state)
{
    static gr_renderer r;
    gr_scene s;
    gr_mesh m;
    unsigned char *mem = NULL;
    double e = 35.0 * 3.14159265358979 / 180.0, sy = sin(e);
    int v = 0, c = 0;
    (void)state;
    plate_scene(&s, &m, GR_METHOD_FAST);
    s.sky.kind = GR_SKY_CONSTANT;
    s.sky.color = gr_v3(0.0f, 0.0f, 0.0f);
    /* no scattering, and the floor's light absorbed: e^-80 over a metre
     * down and back */
    s.water.sigma_a = gr_v3(40.0f, 40.0f, 40.0f);
    s.water.sigma_s = gr_v3(0.0f, 0.0f, 0.0f);
    s.sun.direction = gr_v3((float)cos(e), (float)sy, 0.0f);
    s.sun.from_angles = 0;
    mem = setup(&r, &s, &m);
    for (v = 0; v < 4; v++) {
        int side = (r.fl.normals[v].y < 0.0f) ? 0 : 1;
        const float *sun = &r.fl.sun.irradiance.x;
        for (c = 0; c < 3; c++) {
            double want = fresnel((double)r.fl.sun.dir.y, (double)s.water.ior) *
                          (double)sun[c] * (double)r.fl.sun.dir.y;
            double got = (double)r.fl.waterlight[(6 * v) + (3 * side) + c];
            if (!(want > 0.0) || fabs(got - want) > 1e-5 * want) {
                fail_msg("vertex %d channel %d: %.8g, want R E_sun sin e = %.8g", v, c, got, want);
            }
        }
    }
    assert_true(fabs((double)r.fl.sun.dir.y - sy) < 1e-6);
    free(mem);
}

static void test_none_without_transport(void **state)
{
    static gr_renderer r;
    gr_scene s;
    gr_mesh m;
    unsigned char *mem = NULL;
    (void)state;
    plate_scene(&s, &m, GR_METHOD_FIRST_LIGHT);
    mem = setup(&r, &s, &m);
    assert_null(r.fl.waterlight);
    free(mem);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_matches_integral),
        cmocka_unit_test(test_sun_glint),
        cmocka_unit_test(test_none_without_transport),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
