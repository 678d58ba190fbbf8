/*
 * test_gerstner.c - the Gerstner model and the calm cave: positions and
 * heights against the closed form of Fournier & Reeves / Tessendorf 3.1
 * evaluated here in double (libm), normals against central differences of
 * that closed form, the steepness limit, unit normals, determinism, the
 * flat model, the calm-cave factor and init's errors.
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

#define PI 3.14159265358979323846

static gr_waves_desc base_desc(void)
{
    gr_scene s;
    gr_scene_default(&s);
    s.waves.model = GR_WAVES_GERSTNER;
    s.waves.calm = 1.0f; /* no cave unless a test asks */
    return s.waves;
}

static gr_waves *make(const gr_waves_desc *d, void **mem)
{
    gr_error err;
    gr_waves *w = NULL;
    size_t sz = gr_waves_size_bytes(d);
    assert_true(sz > 0);
    *mem = malloc(sz);
    assert_non_null(*mem);
    if (gr_waves_init(d, 7u, *mem, sz, &w, &err) != GR_OK) {
        fail_msg("%s", err.msg);
    }
    return w;
}

/* The closed form in double, with the steepness scale q and the calm
 * factor (as a function) applied like the library documents. */
static double calm_ref(const gr_waves_desc *d, double x, double z)
{
    double bx0 = (double)d->calm_box[0], bz0 = (double)d->calm_box[1];
    double bx1 = (double)d->calm_box[2], bz1 = (double)d->calm_box[3];
    double calm = (double)d->calm, blend = (double)d->calm_blend;
    double ox = 0.0, oz = 0.0, r, u;
    if (x < bx0) ox = x - bx0;
    if (x > bx1) ox = x - bx1;
    if (z < bz0) oz = z - bz0;
    if (z > bz1) oz = z - bz1;
    r = sqrt(ox * ox + oz * oz);
    if (r <= 0.0) return calm;
    if (blend <= 0.0) return 1.0;
    u = r / blend;
    if (u >= 1.0) return 1.0;
    return calm + (1.0 - calm) * u * u * (3.0 - 2.0 * u);
}

static void closed_form(const gr_waves_desc *d, double q, double x, double z, double t, double p[3])
{
    int i;
    double f = calm_ref(d, x, z);
    p[0] = 0.0;
    p[1] = 0.0;
    p[2] = 0.0;
    for (i = 0; i < d->n_gerstner; i++) {
        const gr_gerstner_wave *g = &d->gerstner[i];
        double a = (double)g->direction * PI / 180.0, dx = sin(a), dz = -cos(a);
        double k = 2.0 * PI / (double)g->wavelength, w = sqrt(9.81 * k);
        double th = k * (dx * x + dz * z) - w * t + (double)g->phase * PI / 180.0;
        double amp = (double)g->amplitude, qa = (double)g->steepness * q * amp;
        p[0] -= qa * dx * sin(th);
        p[1] += amp * cos(th);
        p[2] -= qa * dz * sin(th);
    }
    p[0] = x + f * p[0];
    p[1] = f * p[1];
    p[2] = z + f * p[2];
}

static void check_against_closed_form(const gr_waves_desc *d, double tol_pos, double tol_n)
{
    void *mem = NULL;
    gr_waves *w = make(d, &mem);
    double q = (double)gr_waves_steepness_scale(w);
    const double times[] = {0.0, 0.37, 12.5, 1000.25, 86400.125};
    size_t ti;
    int i;
    gr_test_seed(21);
    for (ti = 0; ti < sizeof times / sizeof times[0]; ti++) {
        gr_waves_update(w, times[ti]);
        for (i = 0; i < 400; i++) {
            float x = 120.0f * gr_test_rnds(), z = -60.0f + 80.0f * gr_test_rnds();
            gr_vec3 pos, n;
            double p[3], px[3], mx[3], pz[3], mz[3], tx[3], tz[3], nn[3], len, h = 1e-4;
            double xd = (double)x, zd = (double)z;
            gr_waves_sample(w, x, z, &pos, &n);
            closed_form(d, q, (double)x, (double)z, times[ti], p);
            gr_test_assert_near((double)pos.x, p[0], tol_pos);
            gr_test_assert_near((double)pos.y, p[1], tol_pos);
            gr_test_assert_near((double)pos.z, p[2], tol_pos);
            /* the normal: d/dz x d/dx of the closed form, central differences */
            closed_form(d, q, xd + h, zd, times[ti], px);
            closed_form(d, q, xd - h, zd, times[ti], mx);
            closed_form(d, q, xd, zd + h, times[ti], pz);
            closed_form(d, q, xd, zd - h, times[ti], mz);
            tx[0] = px[0] - mx[0]; tx[1] = px[1] - mx[1]; tx[2] = px[2] - mx[2];
            tz[0] = pz[0] - mz[0]; tz[1] = pz[1] - mz[1]; tz[2] = pz[2] - mz[2];
            nn[0] = tz[1] * tx[2] - tz[2] * tx[1];
            nn[1] = tz[2] * tx[0] - tz[0] * tx[2];
            nn[2] = tz[0] * tx[1] - tz[1] * tx[0];
            len = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
            gr_test_assert_near((double)n.x, nn[0] / len, tol_n);
            gr_test_assert_near((double)n.y, nn[1] / len, tol_n);
            gr_test_assert_near((double)n.z, nn[2] / len, tol_n);
            gr_test_assert_near(sqrt((double)n.x * (double)n.x + (double)n.y * (double)n.y +
                                     (double)n.z * (double)n.z),
                                1.0, 3e-7);
            assert_true(n.y > 0.0f);
        }
    }
    free(mem);
}

/* Tolerances: float positions to 2e-5 m (rounding of theta ~ k |x| eps
 * at |x| <= 120 m and of the sum), normals to 1e-4 (the same, over a
 * gradient of order k A, plus the O(h^2) of the differences). */
static void test_default_components(void **state)
{
    gr_waves_desc d = base_desc();
    (void)state;
    check_against_closed_form(&d, 2e-5, 1e-4);
}

static void test_steep_components(void **state)
{
    gr_waves_desc d = base_desc();
    (void)state;
    d.n_gerstner = 2;
    d.gerstner[0].direction = 90.0f;
    d.gerstner[0].wavelength = 10.0f;
    d.gerstner[0].amplitude = 0.6f;
    d.gerstner[0].steepness = 0.5f; /* Q k A = 0.188 */
    d.gerstner[0].phase = 10.0f;
    d.gerstner[1].direction = 200.0f;
    d.gerstner[1].wavelength = 3.0f;
    d.gerstner[1].amplitude = 0.2f;
    d.gerstner[1].steepness = 1.0f; /* 0.419 */
    d.gerstner[1].phase = -100.0f;
    check_against_closed_form(&d, 2e-5, 2e-4);
}

/* Sum Q k A = 2: every Q scaled by 0.95 / 2, and the surface does not fold. */
static void test_steepness_limit(void **state)
{
    gr_waves_desc d = base_desc();
    void *mem = NULL;
    gr_waves *w = NULL;
    double sum = 0.0, k;
    int i, j;
    (void)state;
    d.n_gerstner = 2;
    for (i = 0; i < 2; i++) {
        d.gerstner[i].direction = (i == 0) ? 0.0f : 60.0f;
        d.gerstner[i].wavelength = 2.0f * (float)PI; /* k = 1 */
        d.gerstner[i].amplitude = 1.0f;
        d.gerstner[i].steepness = 1.0f;
        d.gerstner[i].phase = 0.0f;
    }
    for (i = 0; i < 2; i++) {
        k = 2.0 * PI / (double)d.gerstner[i].wavelength;
        sum += (double)d.gerstner[i].steepness * k * (double)d.gerstner[i].amplitude;
    }
    w = make(&d, &mem);
    gr_test_assert_near((double)gr_waves_steepness_scale(w), 0.95 / sum, 1e-6);
    check_against_closed_form(&d, 5e-5, 5e-3);
    /* no loops: the x-z map keeps its orientation, so d/dz x d/dx points up */
    for (i = 0; i < 100; i++) {
        for (j = 0; j < 100; j++) {
            gr_vec3 n;
            gr_waves_sample(w, 0.13f * (float)i, 0.13f * (float)j, NULL, &n);
            assert_true(n.y > 0.0f);
        }
    }
    free(mem);
    /* within the limit: untouched */
    d.gerstner[0].amplitude = 0.2f;
    d.gerstner[1].amplitude = 0.2f;
    w = make(&d, &mem);
    assert_true(gr_waves_steepness_scale(w) == 1.0f);
    free(mem);
}

static void test_deterministic(void **state)
{
    gr_waves_desc d = base_desc();
    void *m1 = NULL, *m2 = NULL;
    gr_waves *a, *b;
    int i;
    (void)state;
    a = make(&d, &m1);
    b = make(&d, &m2);
    gr_waves_update(a, 3.25);
    gr_waves_update(b, 3.25);
    for (i = 0; i < 1000; i++) {
        gr_vec3 p[2], n[2];
        float x = (float)i * 0.37f - 100.0f, z = (float)i * -0.11f + 20.0f;
        gr_waves_sample(a, x, z, &p[0], &n[0]);
        gr_waves_sample(b, x, z, &p[1], &n[1]);
        assert_memory_equal(&p[0], &p[1], sizeof p[0]);
        assert_memory_equal(&n[0], &n[1], sizeof n[0]);
    }
    free(m1);
    free(m2);
}

static void test_flat(void **state)
{
    gr_waves_desc d = base_desc();
    void *mem = NULL;
    gr_waves *w;
    gr_vec3 p, n;
    (void)state;
    d.model = GR_WAVES_FLAT;
    w = make(&d, &mem);
    gr_waves_update(w, 5.0);
    gr_waves_sample(w, 3.5f, -2.25f, &p, &n);
    assert_true(p.x == 3.5f && p.y == 0.0f && p.z == -2.25f);
    assert_true(n.x == 0.0f && n.y == 1.0f && n.z == 0.0f);
    assert_int_equal(gr_waves_model(w), GR_WAVES_FLAT);
    free(mem);
}

/* The calm cave: the factor, and the exact positions and normals (with the
 * factor's gradient) across the transition band. */
static void test_calm(void **state)
{
    gr_waves_desc d = base_desc();
    void *mem = NULL;
    gr_waves *w;
    int i;
    float prev = 0.0f;
    (void)state;
    d.calm = 0.2f; /* the defaults: box x [-14, 14], z [-57, 0], blend 2.5 m */
    w = make(&d, &mem);
    assert_true(gr_waves_calm_factor(w, 0.0f, -20.0f) == 0.2f);
    assert_true(gr_waves_calm_factor(w, 14.0f, 0.0f) == 0.2f);
    assert_true(gr_waves_calm_factor(w, 0.0f, 2.5f) == 1.0f);
    assert_true(gr_waves_calm_factor(w, 0.0f, 30.0f) == 1.0f);
    assert_true(gr_waves_calm_factor(w, -20.0f, -20.0f) == 1.0f);
    gr_test_assert_near((double)gr_waves_calm_factor(w, 0.0f, 1.25f), 0.6, 1e-6);
    /* monotone across the entrance */
    for (i = 0; i <= 100; i++) {
        float f = gr_waves_calm_factor(w, 3.0f, -0.5f + 0.035f * (float)i);
        assert_true(f >= prev);
        prev = f;
    }
    /* inside, the displacement is 0.2 of the open sea's, exactly as specified */
    {
        gr_waves_desc open = d;
        void *m2 = NULL;
        gr_waves *o;
        gr_vec3 pc, po;
        open.calm = 1.0f;
        o = make(&open, &m2);
        gr_waves_sample(w, 1.0f, -30.0f, &pc, NULL);
        gr_waves_sample(o, 1.0f, -30.0f, &po, NULL);
        assert_true(pc.y == 0.2f * po.y);
        free(m2);
    }
    free(mem);
    /* positions and normals against the closed form with the factor */
    check_against_closed_form(&d, 2e-5, 1e-4);
    d.calm = 0.0f;
    d.calm_blend = 0.0f; /* a hard edge: allowed, documented as a seam */
    w = make(&d, &mem);
    assert_true(gr_waves_calm_factor(w, 0.0f, 0.0f) == 0.0f);
    assert_true(gr_waves_calm_factor(w, 0.0f, 0.001f) == 1.0f);
    free(mem);
}

static void test_init_errors(void **state)
{
    gr_waves_desc d = base_desc();
    gr_error err;
    gr_waves *w = (gr_waves *)&d;
    static double mem[64 * 1024];
    (void)state;
    assert_int_equal(gr_waves_init(&d, 1u, mem, 16, &w, &err), GR_ERANGE);
    assert_null(w);
    d.gerstner[1].steepness = 2.0f;
    assert_int_equal(gr_waves_init(&d, 1u, mem, sizeof mem, &w, &err), GR_EINVAL);
    assert_string_equal(err.msg, "waves.gerstner: component 2 outside its ranges (docs/scene.md)");
    d = base_desc();
    d.grid = 1;
    assert_int_equal(gr_waves_init(&d, 1u, mem, sizeof mem, &w, &err), GR_EINVAL);
    d = base_desc();
    d.calm_box[0] = 20.0f;
    assert_int_equal(gr_waves_init(&d, 1u, mem, sizeof mem, &w, &err), GR_EINVAL);
    d = base_desc();
    d.model = GR_WAVES_SPECTRUM;
    d.resolution = 100;
    assert_int_equal(gr_waves_size_bytes(&d), 0);
    assert_int_equal(gr_waves_init(&d, 1u, mem, sizeof mem, &w, &err), GR_EINVAL);
    assert_string_equal(err.msg, "waves.resolution = 100: not a power of two in [4, 1024]");
    assert_int_equal(gr_waves_init(NULL, 1u, mem, sizeof mem, &w, &err), GR_EINVAL);
    assert_int_equal(gr_waves_init(&d, 1u, (char *)mem + 4, sizeof mem - 4, &w, &err), GR_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_components),
        cmocka_unit_test(test_steep_components),
        cmocka_unit_test(test_steepness_limit),
        cmocka_unit_test(test_deterministic),
        cmocka_unit_test(test_flat),
        cmocka_unit_test(test_calm),
        cmocka_unit_test(test_init_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
