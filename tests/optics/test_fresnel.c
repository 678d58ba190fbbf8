/*
 * test_fresnel.c - gr_fresnel_dielectric, gr_reflect, gr_refract against
 * the closed forms evaluated independently here in double (libm).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "grotto/optics.h"
#include "gr_test.h"

#define PI 3.14159265358979323846

static void test_normal_incidence(void **state)
{
    const float etas[] = { 1.33f, 1.34f, 1.5f, 1.0f / 1.33f, 1.0f };
    size_t k;
    (void)state;
    for (k = 0; k < sizeof etas / sizeof etas[0]; k++) {
        double n = (double)etas[k];
        double want = ((n - 1.0) / (n + 1.0)) * ((n - 1.0) / (n + 1.0));
        gr_test_assert_near((double)gr_fresnel_dielectric(1.0f, etas[k]), want, 1e-7);
    }
    /* Water: 2.0 % at normal incidence. */
    gr_test_assert_near((double)gr_fresnel_dielectric(1.0f, 1.33f), 0.02006, 1e-4);
}

static void test_air_to_water(void **state)
{
    const float etas[] = { 1.33f, 1.34f };
    int k, deg;
    (void)state;
    for (k = 0; k < 2; k++) {
        for (deg = 0; deg <= 90; deg += 5) {
            double th = deg * PI / 180.0;
            float c = (float)cos(th);
            double want = gr_test_fresnel((double)c, 1.0, (double)etas[k]);
            gr_test_assert_near((double)gr_fresnel_dielectric(c, etas[k]), want, 2e-6);
        }
        for (deg = 0; deg < 1000; deg++) {
            float c = (float)deg / 999.0f;
            double want = gr_test_fresnel((double)c, 1.0, (double)etas[k]);
            gr_test_assert_near((double)gr_fresnel_dielectric(c, etas[k]), want, 2e-6);
        }
    }
}

static void test_water_to_air(void **state)
{
    const double n = 1.33;
    const float eta = (float)(1.0 / n);
    double crit = asin(1.0 / n) * 180.0 / PI; /* 48.75 degrees */
    int deg;
    (void)state;
    for (deg = 0; deg <= 90; deg++) {
        double th = deg * PI / 180.0;
        float c = (float)cos(th);
        float r = gr_fresnel_dielectric(c, eta);
        if (deg > crit + 0.01) {
            assert_true(r == 1.0f);
        } else {
            /* Near the critical angle R rises steeply: compare against the
             * reference at the float cos actually passed, and with eta the
             * float the function saw. */
            double want = gr_test_fresnel((double)c, 1.0, (double)eta);
            gr_test_assert_near((double)r, want, 5e-5);
        }
    }
    /* Just below and beyond the critical angle. */
    assert_true(gr_fresnel_dielectric((float)cos((crit - 1.0) * PI / 180.0), eta) < 1.0f);
    assert_true(gr_fresnel_dielectric((float)cos((crit + 1.0) * PI / 180.0), eta) == 1.0f);
}

/* Transmittance is the same both ways through the interface for the
 * corresponding pair of angles (Stokes relations): T(theta_i, n) =
 * T(theta_t, 1/n). */
static void test_reciprocity(void **state)
{
    const double n = 1.34;
    int deg;
    (void)state;
    for (deg = 0; deg < 90; deg += 3) {
        double th_i = deg * PI / 180.0;
        double th_t = asin(sin(th_i) / n);
        float ra = gr_fresnel_dielectric((float)cos(th_i), (float)n);
        float rw = gr_fresnel_dielectric((float)cos(th_t), (float)(1.0 / n));
        gr_test_assert_near((double)ra, (double)rw, 2e-5);
    }
}

static void test_edges(void **state)
{
    float nan = (float)NAN;
    (void)state;
    assert_true(gr_fresnel_dielectric(0.0f, 1.33f) == 1.0f);
    assert_true(gr_fresnel_dielectric(0.0f, 1.0f) == 1.0f);
    assert_true(gr_fresnel_dielectric(0.0f, 0.75f) == 1.0f);
    assert_true(gr_fresnel_dielectric(-0.5f, 1.33f) == 1.0f); /* clamped to 0 */
    gr_test_assert_near((double)gr_fresnel_dielectric(1.5f, 1.33f), (double)gr_fresnel_dielectric(1.0f, 1.33f), 0.0);
    assert_true(gr_fresnel_dielectric(0.5f, 1.0f) == 0.0f); /* no interface */
    assert_true(gr_fresnel_dielectric(nan, 1.33f) == 1.0f);
    assert_true(gr_fresnel_dielectric(0.5f, nan) == 1.0f);
    assert_true(gr_fresnel_dielectric(0.5f, 0.0f) == 1.0f);
    assert_true(gr_fresnel_dielectric(0.5f, -1.33f) == 1.0f);
    assert_true(gr_fresnel_dielectric(0.5f, (float)INFINITY) == 1.0f);
    /* Always in [0, 1]. */
    {
        int i;
        for (i = 0; i <= 200; i++) {
            float c = (float)i / 200.0f;
            float r1 = gr_fresnel_dielectric(c, 1.33f);
            float r2 = gr_fresnel_dielectric(c, 1.0f / 1.33f);
            assert_true(r1 >= 0.0f && r1 <= 1.0f);
            assert_true(r2 >= 0.0f && r2 <= 1.0f);
        }
    }
}

static double len(gr_vec3 v)
{
    double x = (double)v.x, y = (double)v.y, z = (double)v.z;
    return sqrt(x * x + y * y + z * z);
}

static void test_reflect(void **state)
{
    gr_vec3 n = gr_test_unit(0.2, 1.0, -0.1);
    int k;
    (void)state;
    for (k = 0; k < 32; k++) {
        double a = k * 0.37, b = k * 0.11;
        gr_vec3 d = gr_test_unit(cos(a) * sin(b + 0.1), -fabs(cos(b + 0.1)) - 0.05, sin(a));
        gr_vec3 r = gr_reflect(d, n);
        double dn = (double)gr_v3_dot(d, n), rn = (double)gr_v3_dot(r, n);
        gr_test_assert_near(len(r), 1.0, 1e-6);
        gr_test_assert_near(rn, -dn, 1e-6);
        /* The tangential part is kept. */
        gr_test_assert_near((double)r.x - rn * (double)n.x, (double)d.x - dn * (double)n.x, 1e-6);
        gr_test_assert_near((double)r.z - rn * (double)n.z, (double)d.z - dn * (double)n.z, 1e-6);
    }
    {
        gr_vec3 r = gr_reflect(gr_v3(1.0f, -1.0f, 0.0f), gr_v3(0.0f, 1.0f, 0.0f));
        assert_true(r.x == 1.0f && r.y == 1.0f && r.z == 0.0f);
    }
}

/* Snell: n_i sin_i = n_t sin_t, same plane, continues through the surface. */
static void check_snell(gr_vec3 d, gr_vec3 n, float eta)
{
    gr_vec3 t, ci, ct;
    double sin_i, sin_t;
    int ok = gr_refract(d, n, eta, &t);
    assert_int_equal(ok, 1);
    gr_test_assert_near(len(t), 1.0, 2e-7 * 4);
    ci = gr_v3_cross(d, n);
    ct = gr_v3_cross(t, n);
    sin_i = len(ci);
    sin_t = len(ct);
    gr_test_assert_near(sin_i, (double)eta * sin_t, 2e-6);
    /* Coplanar with d and n, and on the far side. */
    gr_test_assert_near(fabs((double)gr_v3_dot(t, ci)), 0.0, 2e-6);
    assert_true(gr_v3_dot(t, n) < 0.0f);
    /* Tangential components point the same way. */
    assert_true(gr_v3_dot(ci, ct) >= 0.0f);
}

static void test_refract(void **state)
{
    gr_vec3 up = gr_v3(0.0f, 1.0f, 0.0f), t;
    int deg;
    (void)state;
    /* Air into water from above. */
    for (deg = 0; deg < 90; deg += 7) {
        double th = deg * PI / 180.0;
        check_snell(gr_test_unit(sin(th), -cos(th), 0.3 * sin(th)), up, 1.33f);
        check_snell(gr_test_unit(sin(th), -cos(th), 0.0), gr_test_unit(0.1, 1.0, 0.2), 1.34f);
    }
    /* Normal incidence goes straight through. */
    assert_int_equal(gr_refract(gr_v3(0.0f, -1.0f, 0.0f), up, 1.33f, &t), 1);
    gr_test_assert_near((double)t.y, -1.0, 1e-7);
    gr_test_assert_near((double)t.x, 0.0, 1e-7);
    /* Water to air (normal facing down into the water, toward the incident
     * side): below the critical angle it refracts, above it reflects. */
    {
        gr_vec3 nd = gr_v3(0.0f, -1.0f, 0.0f);
        float eta = 1.0f / 1.33f;
        for (deg = 0; deg < 48; deg += 4) {
            double th = deg * PI / 180.0;
            check_snell(gr_test_unit(sin(th), cos(th), 0.0), nd, eta);
        }
        t = gr_v3(7.0f, 7.0f, 7.0f);
        assert_int_equal(gr_refract(gr_test_unit(sin(50.0 * PI / 180.0), cos(50.0 * PI / 180.0), 0.0), nd, eta, &t), 0);
        assert_true(t.x == 7.0f && t.y == 7.0f && t.z == 7.0f); /* untouched */
        /* Agreement with Fresnel's TIR decision away from the edge. */
        for (deg = 0; deg < 90; deg++) {
            double th = deg * PI / 180.0;
            gr_vec3 d = gr_test_unit(sin(th), cos(th), 0.0);
            int ok = gr_refract(d, nd, eta, &t);
            float r = gr_fresnel_dielectric(-gr_v3_dot(d, nd), eta);
            if (ok == 0) {
                assert_true(r == 1.0f);
            } else if (deg < 48) {
                assert_true(r < 1.0f);
            }
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_normal_incidence),
        cmocka_unit_test(test_air_to_water),
        cmocka_unit_test(test_water_to_air),
        cmocka_unit_test(test_reciprocity),
        cmocka_unit_test(test_edges),
        cmocka_unit_test(test_reflect),
        cmocka_unit_test(test_refract),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
