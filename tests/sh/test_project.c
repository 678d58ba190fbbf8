/*
 * test_project.c - direction sets, projection and reconstruction: weights,
 * exactness on polynomials of degree < L, rotation invariance of the
 * per-band energy, env maps (constant map, the texel convention, a
 * hemisphere against the analytic cap), and the sky.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "grotto/sh.h"
#include "grotto/sky.h"
#include "gr_test.h"

#define PI 3.14159265358979323846
#define NMAX (GR_SH_MAX_BANDS * GR_SH_MAX_BANDS)

static void random_unit(double *d)
{
    double n2;
    do {
        d[0] = (double)gr_test_rnds();
        d[1] = (double)gr_test_rnds();
        d[2] = (double)gr_test_rnds();
        n2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    } while (n2 < 1e-3 || n2 > 1.0);
    n2 = sqrt(n2);
    d[0] /= n2;
    d[1] /= n2;
    d[2] /= n2;
}

static void check_set(gr_sh_domain dom, const double *dirs, const double *w, size_t n)
{
    double sum = 0.0;
    size_t i;
    for (i = 0; i < n; i++) {
        const double *d = dirs + 3 * i;
        gr_test_assert_near(d[0] * d[0] + d[1] * d[1] + d[2] * d[2], 1.0, 1e-15);
        if (dom == GR_SH_HEMISPHERE) {
            assert_true(d[1] >= 0.0);
        }
        assert_true(w[i] > 0.0);
        sum += w[i];
    }
    gr_test_assert_near(sum, (dom == GR_SH_HEMISPHERE) ? 2.0 * PI : 4.0 * PI, 1e-12);
}

static void test_direction_sets(void **state)
{
    static const gr_sh_domain doms[] = { GR_SH_SPHERE, GR_SH_HEMISPHERE, GR_SH_SPHERE_SPLIT };
    size_t d;
    (void)state;
    for (d = 0; d < 3; d++) {
        size_t n = gr_sh_dirs_count(doms[d], 17, 23);
        double *dirs = malloc(sizeof(double) * 3 * n), *w = malloc(sizeof(double) * n);
        double *dirs2 = malloc(sizeof(double) * 3 * n), *w2 = malloc(sizeof(double) * n);
        assert_int_equal(n, (doms[d] == GR_SH_SPHERE_SPLIT) ? 2 * 17 * 23 : 17 * 23);
        assert_int_equal(gr_sh_dirs_gauss(doms[d], 17, 23, dirs, w, NULL), GR_OK);
        check_set(doms[d], dirs, w, n);
        assert_int_equal(gr_sh_dirs_stratified(doms[d], 17, 23, 42, dirs, w, NULL), GR_OK);
        check_set(doms[d], dirs, w, n);
        /* a pure function of the seed */
        assert_int_equal(gr_sh_dirs_stratified(doms[d], 17, 23, 42, dirs2, w2, NULL), GR_OK);
        assert_memory_equal(dirs, dirs2, sizeof(double) * 3 * n);
        assert_int_equal(gr_sh_dirs_stratified(doms[d], 17, 23, 43, dirs2, w2, NULL), GR_OK);
        assert_true(memcmp(dirs, dirs2, sizeof(double) * 3 * n) != 0);
        free(dirs);
        free(w);
        free(dirs2);
        free(w2);
    }
    {
        double dd[3], ww[1];
        gr_error err;
        assert_int_equal(gr_sh_dirs_gauss(GR_SH_SPHERE, 0, 4, dd, ww, &err), GR_EINVAL);
        assert_int_equal(gr_sh_dirs_gauss(GR_SH_SPHERE, 4097, 4, dd, ww, &err), GR_EINVAL);
        assert_int_equal(gr_sh_dirs_gauss(GR_SH_SPHERE, 4, 0, dd, ww, &err), GR_EINVAL);
        assert_int_equal(gr_sh_dirs_gauss((gr_sh_domain)7, 1, 1, dd, ww, &err), GR_EINVAL);
        assert_int_equal(gr_sh_dirs_stratified(GR_SH_SPHERE, 1, 1, 0, NULL, ww, &err), GR_EINVAL);
        assert_int_equal(gr_sh_dirs_count((gr_sh_domain)7, 1, 1), 0);
    }
}

/* The stratified rule puts one direction in each equal-area cell: for the
 * sphere, cell row i holds cos(theta) = world y in [1 - 2(i+1)/n, 1 - 2i/n]. */
static void test_stratified_cells(void **state)
{
    int nt = 9, np = 5, i, j;
    double dirs[3 * 45], w[45];
    (void)state;
    assert_int_equal(gr_sh_dirs_stratified(GR_SH_SPHERE, nt, np, 7, dirs, w, NULL), GR_OK);
    for (i = 0; i < nt; i++) {
        for (j = 0; j < np; j++) {
            double y = dirs[3 * (i * np + j) + 1];
            double phi = atan2(-dirs[3 * (i * np + j) + 2], dirs[3 * (i * np + j)]);
            if (phi < 0.0) {
                phi += 2.0 * PI;
            }
            assert_true(y <= 1.0 - 2.0 * i / nt + 1e-15 && y >= 1.0 - 2.0 * (i + 1) / nt - 1e-15);
            assert_true(phi >= 2.0 * PI * j / np - 1e-12 && phi <= 2.0 * PI * (j + 1) / np + 1e-12);
        }
    }
}

static double monomial(const double *d, int a, int b, int c)
{
    return pow(d[0], a) * pow(d[1], b) * pow(d[2], c);
}

typedef struct mono {
    int a, b, c;
} mono;

static void mono_fn(void *ud, const double *dir, double *v)
{
    const mono *m = ud;
    v[0] = monomial(dir, m->a, m->b, m->c);
    v[1] = 2.0 - v[0];
}

/* Every monomial x^a y^b z^c with a + b + c < L is band-limited to L
 * bands, and the Gauss rule (L, 2L) integrates its products with y_k
 * exactly: projection then reconstruction gives the monomial back. */
static void test_polynomials_exact(void **state)
{
    int L;
    (void)state;
    gr_test_seed(17);
    for (L = 1; L <= 8; L++) {
        int nt = L, np = 2 * L, a, b, c, i;
        size_t n = gr_sh_dirs_count(GR_SH_SPHERE, nt, np);
        double *dirs = malloc(sizeof(double) * 3 * n), *w = malloc(sizeof(double) * n);
        assert_int_equal(gr_sh_dirs_gauss(GR_SH_SPHERE, nt, np, dirs, w, NULL), GR_OK);
        for (a = 0; a < L; a++) {
            for (b = 0; a + b < L; b++) {
                for (c = 0; a + b + c < L; c++) {
                    double coef[2 * NMAX];
                    mono m;
                    m.a = a;
                    m.b = b;
                    m.c = c;
                    assert_int_equal(gr_sh_project_fn_d(L, n, dirs, w, mono_fn, &m, 2, coef, NULL),
                                     GR_OK);
                    for (i = 0; i < 20; i++) {
                        double d[3];
                        random_unit(d);
                        gr_test_assert_near(gr_sh_reconstruct_d(L, coef, d[0], d[1], d[2]),
                                            monomial(d, a, b, c), 1e-12);
                        gr_test_assert_near(gr_sh_reconstruct_d(L, coef + L * L, d[0], d[1], d[2]),
                                            2.0 - monomial(d, a, b, c), 1e-12);
                    }
                }
            }
        }
        free(dirs);
        free(w);
    }
}

/* project_samples and project_fn are the same sums: same bits. */
static void test_samples_equal_fn(void **state)
{
    int nt = 6, np = 12, L = 5;
    size_t n = (size_t)(nt * np), i;
    double dirs[3 * 72], w[72], vals[2 * 72], a[2 * 25], b[2 * 25];
    mono m = { 1, 2, 0 };
    (void)state;
    assert_int_equal(gr_sh_dirs_stratified(GR_SH_SPHERE, nt, np, 1, dirs, w, NULL), GR_OK);
    for (i = 0; i < n; i++) {
        mono_fn(&m, dirs + 3 * i, vals + 2 * i);
    }
    assert_int_equal(gr_sh_project_samples_d(L, n, dirs, w, vals, 2, a, NULL), GR_OK);
    assert_int_equal(gr_sh_project_fn_d(L, n, dirs, w, mono_fn, &m, 2, b, NULL), GR_OK);
    assert_memory_equal(a, b, sizeof a);
    assert_int_equal(gr_sh_project_samples_d(0, n, dirs, w, vals, 2, a, NULL), GR_EINVAL);
    assert_int_equal(gr_sh_project_samples_d(L, n, dirs, w, vals, 17, a, NULL), GR_EINVAL);
    assert_int_equal(gr_sh_project_samples_d(L, n, NULL, w, vals, 1, a, NULL), GR_EINVAL);
    assert_int_equal(gr_sh_project_fn_d(L, n, dirs, w, NULL, NULL, 1, a, NULL), GR_EINVAL);
}

/* f(w) = sum_k c_k y_k(R w) for a fixed rotation R: band-limited like f, so
 * the exact rule gives its coefficients, whose per-band energy must equal
 * that of c. */
typedef struct rot_fn {
    int L;
    const double *c;
    double R[9];
} rot_fn;

static void rotated(void *ud, const double *d, double *v)
{
    const rot_fn *r = ud;
    double e[3];
    int i;
    for (i = 0; i < 3; i++) {
        e[i] = r->R[3 * i] * d[0] + r->R[3 * i + 1] * d[1] + r->R[3 * i + 2] * d[2];
    }
    v[0] = gr_sh_reconstruct_d(r->L, r->c, e[0], e[1], e[2]);
}

static void test_rotation_invariant_energy(void **state)
{
    int L = 8, nt = 8, np = 16, k, l, m;
    size_t n = (size_t)(nt * np);
    double dirs[3 * 128], w[128], c[64], out[64];
    rot_fn r;
    /* R = rotation by 0.9 rad about the unit axis (1, 2, 3)/sqrt(14) (Rodrigues) */
    double ax = 1 / sqrt(14.0), ay = 2 / sqrt(14.0), az = 3 / sqrt(14.0), t = 0.9;
    double cs = cos(t), sn = sin(t), C = 1 - cs;
    (void)state;
    r.R[0] = cs + ax * ax * C;
    r.R[1] = ax * ay * C - az * sn;
    r.R[2] = ax * az * C + ay * sn;
    r.R[3] = ay * ax * C + az * sn;
    r.R[4] = cs + ay * ay * C;
    r.R[5] = ay * az * C - ax * sn;
    r.R[6] = az * ax * C - ay * sn;
    r.R[7] = az * ay * C + ax * sn;
    r.R[8] = cs + az * az * C;
    gr_test_seed(23);
    for (k = 0; k < 64; k++) {
        c[k] = (double)gr_test_rnds();
    }
    r.L = L;
    r.c = c;
    assert_int_equal(gr_sh_dirs_gauss(GR_SH_SPHERE, nt, np, dirs, w, NULL), GR_OK);
    assert_int_equal(gr_sh_project_fn_d(L, n, dirs, w, rotated, &r, 1, out, NULL), GR_OK);
    for (l = 0; l < L; l++) {
        double e0 = 0.0, e1 = 0.0, diff = 0.0;
        for (m = -l; m <= l; m++) {
            e0 += c[l * (l + 1) + m] * c[l * (l + 1) + m];
            e1 += out[l * (l + 1) + m] * out[l * (l + 1) + m];
            diff += fabs(out[l * (l + 1) + m] - c[l * (l + 1) + m]);
        }
        gr_test_assert_near(e1, e0, 1e-12);
        if (l > 0) {
            assert_true(diff > 1e-3); /* the rotation did change the coefficients */
        }
    }
}

static gr_envmap make_map(int w, int h, float v)
{
    gr_envmap m;
    int i;
    m.width = w;
    m.height = h;
    m.rgb = malloc(sizeof(float) * 3 * (size_t)(w * h));
    for (i = 0; i < 3 * w * h; i++) {
        m.rgb[i] = v;
    }
    return m;
}

static void test_envmap_constant(void **state)
{
    gr_envmap m = make_map(32, 16, 0.75f);
    double out[3 * 36];
    int k, c, sub;
    (void)state;
    for (sub = 1; sub <= 3; sub++) {
        assert_int_equal(gr_sh_project_envmap(&m, 6, sub, 2.0, out, NULL), GR_OK);
        for (c = 0; c < 3; c++) {
            gr_test_assert_near(out[c * 36], sqrt(4.0 * PI) * 1.5, 1e-12);
            for (k = 1; k < 36; k++) {
                int l = (int)sqrt((double)k);
                /* exactly zero (to rounding) when the texel rule is exact
                 * for P_l in cos(theta); O(1/H^2) otherwise */
                gr_test_assert_near(out[c * 36 + k], 0.0, (2 * sub - 1 >= l) ? 1e-12 : 5e-2);
            }
        }
    }
    assert_int_equal(gr_sh_project_envmap(&m, 6, 0, 1.0, out, NULL), GR_EINVAL);
    assert_int_equal(gr_sh_project_envmap(&m, 6, 9, 1.0, out, NULL), GR_EINVAL);
    assert_int_equal(gr_sh_project_envmap(&m, 17, 1, 1.0, out, NULL), GR_EINVAL);
    assert_int_equal(gr_sh_project_envmap(&m, 4, 1, (double)INFINITY, out, NULL), GR_EINVAL);
    assert_int_equal(gr_sh_project_envmap(NULL, 4, 1, 1.0, out, NULL), GR_EINVAL);
    free(m.rgb);
}

/* The upper half of the rows lit: the hemisphere cap about world y, whose
 * coefficients gr_sh_zonal_cap gives in closed form. With sub = 8 the
 * per-row rule is exact for every P_l, l < 16, and 32 columns make every
 * m < 16 sum to zero. */
static void test_envmap_hemisphere(void **state)
{
    gr_envmap m = make_map(32, 6, 0.0f);
    double out[3 * NMAX], z[GR_SH_MAX_BANDS];
    int i, l, mm, L = GR_SH_MAX_BANDS;
    (void)state;
    for (i = 0; i < 3 * 32 * 3; i++) {
        m.rgb[i] = 1.0f;
    }
    gr_sh_zonal_cap(L, 0.0, z);
    assert_int_equal(gr_sh_project_envmap(&m, L, 8, 1.0, out, NULL), GR_OK);
    for (l = 0; l < L; l++) {
        for (mm = -l; mm <= l; mm++) {
            gr_test_assert_near(out[l * (l + 1) + mm], (mm == 0) ? z[l] : 0.0, 1e-12);
        }
    }
    free(m.rgb);
}

/* One lit texel projects to about its solid angle times y_k at its centre,
 * the centre direction coming from grotto/sky.h's convention. */
static void test_envmap_texel_convention(void **state)
{
    int W = 64, H = 32, c = 40, r = 9, ch, k;
    gr_envmap m = make_map(W, H, 0.0f);
    double out[3 * 16], y[16];
    double ph = 2.0 * PI * (c + 0.5) / W - PI, th = PI * (r + 0.5) / H;
    double d[3] = { sin(th) * sin(ph), cos(th), -sin(th) * cos(ph) };
    double omega = (2.0 * PI / W) * (cos(PI * r / H) - cos(PI * (r + 1) / H));
    gr_real u = 0, v = 0;
    (void)state;
    for (ch = 0; ch < 3; ch++) {
        m.rgb[3 * (r * W + c) + ch] = (float)(ch + 1);
    }
    gr_envmap_uv(gr_v3((float)d[0], (float)d[1], (float)d[2]), &u, &v);
    gr_test_assert_near((double)u, (c + 0.5) / W, 1e-5);
    gr_test_assert_near((double)v, (r + 0.5) / H, 1e-5);
    assert_int_equal(gr_sh_project_envmap(&m, 4, 4, 1.0, out, NULL), GR_OK);
    gr_sh_eval_d(4, d[0], d[1], d[2], y);
    for (ch = 0; ch < 3; ch++) {
        for (k = 0; k < 16; k++) {
            gr_test_assert_near(out[ch * 16 + k], (ch + 1) * omega * y[k], 2e-4 * (ch + 1));
        }
    }
    free(m.rgb);
}

static void test_sky(void **state)
{
    gr_sky_desc desc;
    gr_sun_desc sun;
    gr_sky sky;
    gr_envmap m = make_map(16, 8, 0.5f);
    double out[3 * 25], hi[3 * 25];
    gr_sh_sky_config cfg = gr_sh_sky_config_default();
    int k;
    (void)state;
    memset(&desc, 0, sizeof desc);
    memset(&sun, 0, sizeof sun);
    sun.direction = gr_test_unit(0.3, 0.8, -0.5);
    desc.kind = GR_SKY_CONSTANT;
    desc.color = gr_v3(0.25f, 0.5f, 1.0f);
    desc.intensity = 1.0f;
    desc.turbidity = 3.0f;
    assert_int_equal(gr_sky_init(&sky, &desc, &sun, NULL, NULL), GR_OK);
    assert_int_equal(gr_sh_project_sky(&sky, 5, NULL, out, NULL), GR_OK);
    gr_test_assert_near(out[0], sqrt(4.0 * PI) * 0.25, 1e-11);
    gr_test_assert_near(out[25], sqrt(4.0 * PI) * 0.5, 1e-11);
    gr_test_assert_near(out[50], sqrt(4.0 * PI) * 1.0, 1e-11);
    for (k = 1; k < 25; k++) {
        gr_test_assert_near(out[k], 0.0, 1e-11);
    }
    /* env map sky: the map times the intensity */
    desc.kind = GR_SKY_ENVMAP;
    desc.intensity = 4.0f;
    assert_int_equal(gr_sky_init(&sky, &desc, &sun, &m, NULL), GR_OK);
    assert_int_equal(gr_sh_project_sky(&sky, 5, NULL, out, NULL), GR_OK);
    gr_test_assert_near(out[0], sqrt(4.0 * PI) * 2.0, 1e-11);
    /* analytic sky: the default rule agrees with one twice as fine */
    desc.kind = GR_SKY_ANALYTIC;
    desc.intensity = 1.0f;
    assert_int_equal(gr_sky_init(&sky, &desc, &sun, NULL, NULL), GR_OK);
    assert_int_equal(gr_sh_project_sky(&sky, 5, NULL, out, NULL), GR_OK);
    cfg.n_theta *= 2;
    cfg.n_phi *= 2;
    assert_int_equal(gr_sh_project_sky(&sky, 5, &cfg, hi, NULL), GR_OK);
    assert_true(out[0] > 0.0);
    for (k = 0; k < 75; k++) {
        gr_test_assert_near(out[k], hi[k], 1e-5 * fabs(hi[k - (k % 25)]));
    }
    cfg.n_theta = 0;
    assert_int_equal(gr_sh_project_sky(&sky, 5, &cfg, out, NULL), GR_EINVAL);
    assert_int_equal(gr_sh_project_sky(NULL, 5, NULL, out, NULL), GR_EINVAL);
    free(m.rgb);
}

static void test_reconstruct_float(void **state)
{
    double c[36], d[3];
    gr_real cf[36];
    int k, i;
    (void)state;
    gr_test_seed(9);
    for (k = 0; k < 36; k++) {
        c[k] = (double)gr_test_rnds();
        cf[k] = (float)c[k];
    }
    for (i = 0; i < 100; i++) {
        gr_vec3 v;
        random_unit(d);
        v = gr_v3((float)d[0], (float)d[1], (float)d[2]);
        gr_test_assert_near((double)gr_sh_reconstruct_f(6, cf, v),
                            gr_sh_reconstruct_d(6, c, (double)v.x, (double)v.y, (double)v.z), 1e-5);
    }
    assert_true(gr_sh_reconstruct_d(0, c, 0, 1, 0) == 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_direction_sets),
        cmocka_unit_test(test_stratified_cells),
        cmocka_unit_test(test_polynomials_exact),
        cmocka_unit_test(test_samples_equal_fn),
        cmocka_unit_test(test_rotation_invariant_energy),
        cmocka_unit_test(test_envmap_constant),
        cmocka_unit_test(test_envmap_hemisphere),
        cmocka_unit_test(test_envmap_texel_convention),
        cmocka_unit_test(test_sky),
        cmocka_unit_test(test_reconstruct_float),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
