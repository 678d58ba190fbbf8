/*
 * test_water.c - the water presets (gr_water_preset and friends) and the
 * Henyey-Greenstein phase function and sampler, against closed forms and
 * quadratures evaluated here in double (libm), and against gr_sh_zonal_hg.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "grotto/optics.h"
#include "grotto/sh.h"
#include "gr_test.h"

#define PI 3.14159265358979323846

static const char *const all_names[] = {
    "pure", "clear-ocean", "jerlov-I", "jerlov-IA", "jerlov-IB", "jerlov-II", "jerlov-III",
    "jerlov-1C", "jerlov-3C", "jerlov-5C", "jerlov-7C", "jerlov-9C",
};
#define N_NAMES ((int)(sizeof all_names / sizeof all_names[0]))

static gr_water_optics get(const char *name)
{
    gr_water_optics w;
    gr_error err;
    memset(&w, 0, sizeof w);
    assert_int_equal(gr_water_preset(name, &w, &err), GR_OK);
    return w;
}

static double ch(gr_vec3 v, int c) { return (c == 0) ? (double)v.x : ((c == 1) ? (double)v.y : (double)v.z); }
static double sigma_t(gr_water_optics w, int c) { return ch(w.sigma_a, c) + ch(w.sigma_s, c); }

/* ---- presets ---------------------------------------------------------------- */

static void test_every_preset(void **state)
{
    int i, j, c;
    (void)state;
    assert_int_equal(gr_water_preset_count(), N_NAMES);
    assert_null(gr_water_preset_name(-1));
    assert_null(gr_water_preset_name(N_NAMES));
    for (i = 0; i < N_NAMES; i++) {
        const char *n = gr_water_preset_name(i);
        gr_water_optics w;
        assert_non_null(n);
        assert_string_equal(n, all_names[i]);
        for (j = 0; j < i; j++) {
            assert_true(strcmp(n, gr_water_preset_name(j)) != 0);
        }
        w = get(n);
        for (c = 0; c < 3; c++) {
            assert_true(isfinite(ch(w.sigma_a, c)) && isfinite(ch(w.sigma_s, c)));
            assert_true(ch(w.sigma_a, c) > 0.0 && ch(w.sigma_s, c) > 0.0);
            assert_true(sigma_t(w, c) < 10.0); /* 1/m: no natural sea is denser */
        }
        assert_true(isfinite((double)w.g));
        assert_true(w.g >= 0.0f && w.g <= 0.924f);
    }
}

static void test_case_and_values(void **state)
{
    gr_water_optics a, b;
    (void)state;
    /* ASCII case is ignored. */
    a = get("jerlov-IA");
    b = get("JERLOV-ia");
    assert_memory_equal(&a, &b, sizeof a);
    /* Published numbers (Pope & Fry 1997; Solonenko & Mobley 2015): R G B at
     * 600, 550, 450 nm. */
    a = get("pure");
    gr_test_assert_near((double)a.sigma_a.x, 0.2224, 1e-7);
    gr_test_assert_near((double)a.sigma_a.y, 0.0565, 1e-7);
    gr_test_assert_near((double)a.sigma_a.z, 0.00922, 1e-8);
    assert_true(a.g == 0.0f); /* molecular scattering only */
    assert_true(get("clear-ocean").g == 0.0f);
    a = get("jerlov-III");
    gr_test_assert_near((double)a.sigma_a.z, 0.0388, 1e-7);
    gr_test_assert_near((double)a.sigma_s.z, 1.38, 1e-6);
    a = get("jerlov-9C");
    gr_test_assert_near((double)a.sigma_a.y, 0.348, 1e-7);
    gr_test_assert_near((double)a.sigma_s.x, 2.69, 1e-6);
    /* g of 9C recomposed here: particle part b - b_w, b_w after Solonenko &
     * Mobley eq. 8, particle mean cosine 0.924. */
    {
        const double lam[3] = { 600.0, 550.0, 450.0 };
        double bs = 0.0, bp = 0.0;
        int c;
        for (c = 0; c < 3; c++) {
            double bw = 5.83e-3 * pow(400.0 / lam[c], 4.322);
            bs += ch(a.sigma_s, c);
            bp += ch(a.sigma_s, c) - bw;
        }
        gr_test_assert_near((double)a.g, 0.924 * bp / bs, 1e-5);
    }
    /* Clear water scatters little: Jerlov I is nearly molecular. */
    assert_true(get("jerlov-I").g < 0.2f);
    assert_true(get("jerlov-II").g > 0.9f);
}

static void test_ordering(void **state)
{
    static const char *const oceanic[] = { "pure", "jerlov-I", "jerlov-IA", "jerlov-IB", "jerlov-II", "jerlov-III" };
    static const char *const coastal[] = { "jerlov-1C", "jerlov-3C", "jerlov-5C", "jerlov-7C", "jerlov-9C" };
    int i, c;
    (void)state;
    for (c = 0; c < 3; c++) {
        for (i = 1; i < 6; i++) {
            assert_true(sigma_t(get(oceanic[i - 1]), c) < sigma_t(get(oceanic[i]), c));
        }
        for (i = 1; i < 5; i++) {
            assert_true(sigma_t(get(coastal[i - 1]), c) < sigma_t(get(coastal[i]), c));
            /* coastal turbidity comes with more absorption in the blue */
            if (c == 2) {
                assert_true(ch(get(coastal[i - 1]).sigma_a, c) < ch(get(coastal[i]).sigma_a, c));
            }
        }
        assert_true(sigma_t(get("jerlov-9C"), c) > 10.0 * sigma_t(get("jerlov-I"), c));
    }
    /* Clear water is blue: red is absorbed most, blue least. */
    for (i = 0; i < 4; i++) {
        gr_water_optics w = get(oceanic[i]);
        assert_true(w.sigma_a.x > w.sigma_a.y && w.sigma_a.y > w.sigma_a.z);
    }
}

static void test_unknown_name(void **state)
{
    gr_water_optics w, before;
    gr_error err;
    char longname[200];
    int i;
    (void)state;
    memset(&w, 0x5a, sizeof w);
    before = w;
    assert_int_equal(gr_water_preset("jerlov-X", &w, &err), GR_EINVAL);
    assert_int_equal(err.code, GR_EINVAL);
    assert_memory_equal(&w, &before, sizeof w); /* untouched */
    assert_non_null(strstr(err.msg, "\"jerlov-X\""));
    for (i = 0; i < N_NAMES; i++) {
        char quoted[32];
        /* each valid name, as a whole item of the list */
        strcpy(quoted, all_names[i]);
        strcat(quoted, (i + 1 < N_NAMES) ? "," : ")");
        assert_non_null(strstr(err.msg, quoted));
    }
    assert_int_equal(gr_water_preset("", &w, &err), GR_EINVAL);
    assert_int_equal(gr_water_preset("pure ", &w, &err), GR_EINVAL);
    assert_int_equal(gr_water_preset("pur", &w, &err), GR_EINVAL);
    /* A very long name is shortened so the list still fits. */
    memset(longname, 'x', sizeof longname - 1);
    longname[sizeof longname - 1] = '\0';
    assert_int_equal(gr_water_preset(longname, &w, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "jerlov-9C)"));
    assert_non_null(strstr(err.msg, "...\""));
    /* NULL arguments, NULL err. */
    assert_int_equal(gr_water_preset(NULL, &w, &err), GR_EINVAL);
    assert_true(err.msg[0] != '\0');
    assert_int_equal(gr_water_preset("pure", NULL, &err), GR_EINVAL);
    assert_int_equal(gr_water_preset("nope", &w, NULL), GR_EINVAL);
    assert_int_equal(gr_water_preset("pure", &w, NULL), GR_OK);
}

/* ---- Henyey-Greenstein ----------------------------------------------------------- */

static const float test_g[] = { -0.9f, -0.5f, -0.1f, 0.0f, 0.001f, 0.3f, 0.7f, 0.9f, 0.95f };
#define N_G ((int)(sizeof test_g / sizeof test_g[0]))

static double hg_ref(double t, double g)
{
    return (1.0 - g * g) / (4.0 * PI * pow(1.0 + g * g - 2.0 * g * t, 1.5));
}

/* 2 pi integral_-1^1 f(t) gr_phase_hg(t, g) dt by composite Simpson with n
 * (even) intervals; f(t) = t^k. */
static double sphere_moment(float g, int k, int n)
{
    double h = 2.0 / n, s = 0.0;
    int i;
    for (i = 0; i <= n; i++) {
        double t = -1.0 + i * h;
        double w = (i == 0 || i == n) ? 1.0 : ((i % 2) ? 4.0 : 2.0);
        s += w * pow(t, k) * (double)gr_phase_hg((float)t, g);
    }
    return 2.0 * PI * s * h / 3.0;
}

static void test_hg_closed_form(void **state)
{
    int k, i;
    (void)state;
    for (k = 0; k < N_G; k++) {
        for (i = 0; i <= 2000; i++) {
            float t = -1.0f + (float)i / 1000.0f;
            double want = hg_ref((double)t, (double)test_g[k]);
            double got = (double)gr_phase_hg(t, test_g[k]);
            assert_true(fabs(got - want) <= 1e-6 * want);
            /* p(t, g) = p(-t, -g), to the bit */
            assert_true(gr_phase_hg(-t, -test_g[k]) == gr_phase_hg(t, test_g[k]));
        }
    }
    /* isotropic at g = 0; forward peak for g > 0 */
    gr_test_assert_near((double)gr_phase_hg(0.3f, 0.0f), 1.0 / (4.0 * PI), 1e-8);
    assert_true(gr_phase_hg(1.0f, 0.9f) > 100.0f * gr_phase_hg(0.0f, 0.9f));
    /* edges: NaN t gives 0, NaN g counts as 0, |g| >= 1 is clamped */
    assert_true(gr_phase_hg(NAN, 0.5f) == 0.0f);
    gr_test_assert_near((double)gr_phase_hg(0.5f, NAN), 1.0 / (4.0 * PI), 1e-8);
    assert_true(isfinite((double)gr_phase_hg(1.0f, 1.0f)));
    assert_true(gr_phase_hg(1.0f, 1.0f) == gr_phase_hg(1.0f, GR_HG_G_MAX));
    assert_true(gr_phase_hg(2.0f, 0.5f) == gr_phase_hg(1.0f, 0.5f));
}

static void test_hg_normalised_and_mean(void **state)
{
    int k;
    (void)state;
    for (k = 0; k < N_G; k++) {
        gr_test_assert_near(sphere_moment(test_g[k], 0, 400000), 1.0, 1e-5);
        gr_test_assert_near(sphere_moment(test_g[k], 1, 400000), (double)test_g[k], 1e-5);
    }
}

static void test_hg_sh_zonal(void **state)
{
    const int L = 8, n = 400000;
    int k, l, i;
    (void)state;
    for (k = 0; k < N_G; k++) {
        double z[GR_SH_MAX_BANDS], proj[8] = { 0 };
        double h = 2.0 / n;
        gr_sh_zonal_hg(L, (double)test_g[k], z);
        for (i = 0; i <= n; i++) {
            double t = -1.0 + i * h, p0 = 1.0, p1 = t;
            double w = ((i == 0 || i == n) ? 1.0 : ((i % 2) ? 4.0 : 2.0)) * h / 3.0;
            double f = (double)gr_phase_hg((float)t, test_g[k]);
            for (l = 0; l < L; l++) {
                double pl = (l == 0) ? 1.0 : p1;
                if (l >= 2) {
                    double p2 = ((2.0 * l - 1.0) * t * p1 - (l - 1.0) * p0) / l;
                    p0 = p1;
                    p1 = p2;
                    pl = p2;
                }
                proj[l] += w * f * pl;
            }
        }
        for (l = 0; l < L; l++) {
            double kl = sqrt((2.0 * l + 1.0) / (4.0 * PI));
            gr_test_assert_near(2.0 * PI * kl * proj[l], z[l], 2e-5);
        }
    }
}

static double hg_cdf(double t, double g)
{
    if (g == 0.0) {
        return 0.5 * (t + 1.0);
    }
    return (1.0 - g * g) / (2.0 * g) * (1.0 / sqrt(1.0 + g * g - 2.0 * g * t) - 1.0 / (1.0 + g));
}

static void test_hg_sampler(void **state)
{
    const int n = 100000;
    int k, i;
    (void)state;
    for (k = 0; k < N_G; k++) {
        float g = test_g[k], prev = -2.0f;
        double mean = 0.0;
        assert_true(gr_phase_hg_sample(0.0f, g) == -1.0f);
        gr_test_assert_near((double)gr_phase_hg_sample(0.99999994f, g), 1.0, 1e-5);
        for (i = 0; i < n; i++) {
            float u = ((float)i + 0.5f) / (float)n;
            float t = gr_phase_hg_sample(u, g);
            assert_true(t >= -1.0f && t <= 1.0f);
            assert_true(t >= prev); /* monotone in u */
            prev = t;
            /* the CDF at the sample is u; judged in t through the density */
            {
                double err = hg_cdf((double)t, (double)g) - (double)u;
                double slope = 2.0 * PI * hg_ref((double)t, (double)g);
                assert_true(fabs(err) <= 2e-7 + 2e-6 * slope);
            }
            mean += (double)t;
        }
        /* stratified mean of the samples = the mean cosine g */
        gr_test_assert_near(mean / n, (double)g, 2e-5);
    }
    /* g = 0: exactly 2u - 1 */
    for (i = 0; i < 1000; i++) {
        float u = (float)i / 1000.0f;
        assert_true(gr_phase_hg_sample(u, 0.0f) == 2.0f * u - 1.0f);
    }
    /* small g tends continuously to the isotropic case */
    gr_test_assert_near((double)gr_phase_hg_sample(0.25f, 1e-7f), -0.5, 1e-6);
    /* edges */
    assert_true(gr_phase_hg_sample(NAN, 0.0f) == 0.0f);
    assert_true(gr_phase_hg_sample(0.3f, NAN) == gr_phase_hg_sample(0.3f, 0.0f));
    assert_true(gr_phase_hg_sample(-1.0f, 0.5f) == -1.0f);
    assert_true(gr_phase_hg_sample(2.0f, 0.5f) == 1.0f);
    assert_true(isfinite((double)gr_phase_hg_sample(0.5f, 1.0f)));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_preset),
        cmocka_unit_test(test_case_and_values),
        cmocka_unit_test(test_ordering),
        cmocka_unit_test(test_unknown_name),
        cmocka_unit_test(test_hg_closed_form),
        cmocka_unit_test(test_hg_normalised_and_mean),
        cmocka_unit_test(test_hg_sh_zonal),
        cmocka_unit_test(test_hg_sampler),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
