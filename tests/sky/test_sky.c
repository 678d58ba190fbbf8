/*
 * test_sky.c - the env map convention and bilinear lookup, the Preetham
 * analytic sky against a reference evaluated independently here in double
 * (libm), the constant and env map skies, and the sun disc.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "grotto/sky.h"
#include "gr_test.h"

#define PI 3.14159265358979323846

static void assert_rel(double got, double want, double rel)
{
    gr_test_assert_near(got, want, rel * fabs(want) + 1e-12);
}

/* The direction of (u, v) under the sky.h convention, inverted by hand:
 * phi = 2 pi u - pi = atan2(d.x, -d.z), theta = pi v = acos(d.y). */
static gr_vec3 dir_of_uv(double u, double v)
{
    double phi = 2.0 * PI * u - PI, th = PI * v;
    return gr_v3((float)(sin(th) * sin(phi)), (float)cos(th), (float)(-sin(th) * cos(phi)));
}

/* ---- gr_envmap_uv --------------------------------------------------------- */

static void check_uv(gr_vec3 d, double want_u, double want_v)
{
    float u = -1.0f, v = -1.0f;
    gr_envmap_uv(d, &u, &v);
    gr_test_assert_near((double)u, want_u, 1e-6);
    gr_test_assert_near((double)v, want_v, 1e-6);
}

static void test_uv_axes(void **state)
{
    float u, v;
    int i;
    (void)state;
    check_uv(gr_v3(0.0f, 0.0f, -1.0f), 0.5, 0.5);  /* atan2(0, 1) = 0 */
    check_uv(gr_v3(1.0f, 0.0f, 0.0f), 0.75, 0.5);  /* atan2(1, 0) = pi/2 */
    check_uv(gr_v3(-1.0f, 0.0f, 0.0f), 0.25, 0.5); /* atan2(-1, 0) = -pi/2 */
    /* +z: atan2(+0, -1) = pi, so u = 1 (the seam: same as u = 0). */
    check_uv(gr_v3(0.0f, 0.0f, 1.0f), 1.0, 0.5);
    gr_envmap_uv(gr_v3(0.0f, 1.0f, 0.0f), &u, &v);
    assert_true(v == 0.0f && u >= 0.0f && u <= 1.0f); /* zenith: row 0 */
    gr_envmap_uv(gr_v3(0.0f, -1.0f, 0.0f), &u, &v);
    gr_test_assert_near((double)v, 1.0, 1e-7);
    assert_true(u >= 0.0f && u <= 1.0f);
    /* Between axes. */
    check_uv(gr_test_unit(1.0, 0.0, -1.0), 0.625, 0.5);
    check_uv(gr_test_unit(-1.0, 0.0, -1.0), 0.375, 0.5);
    check_uv(gr_test_unit(0.0, 1.0, -1.0), 0.5, 0.25);
    check_uv(gr_test_unit(1.0, -1.0, 0.0), 0.75, 0.75);
    /* Against the formula in double. */
    for (i = 0; i < 200; i++) {
        double a = i * 0.731, b = i * 0.377;
        gr_vec3 d = gr_test_unit(cos(a) * cos(b), sin(b), sin(a) * cos(b) - 0.01);
        double wu = (atan2((double)d.x, -(double)d.z) + PI) / (2.0 * PI);
        double wv = acos((double)d.y) / PI;
        check_uv(d, wu, wv);
    }
    /* NaN stays in [0, 1]. */
    gr_envmap_uv(gr_v3((float)NAN, 0.0f, 0.0f), &u, &v);
    assert_true(u >= 0.0f && u <= 1.0f && v >= 0.0f && v <= 1.0f);
}

/* ---- gr_envmap_lookup ----------------------------------------------------- */

enum { MW = 8, MH = 4 };
static float map_rgb[3 * MW * MH];

static double tex(int c, int r, int k) { return (double)(c * 10 + r * 100 + k) + 1.0; }

static gr_envmap make_map(void)
{
    gr_envmap m;
    int c, r, k;
    for (r = 0; r < MH; r++) {
        for (c = 0; c < MW; c++) {
            for (k = 0; k < 3; k++) {
                map_rgb[3 * (r * MW + c) + k] = (float)tex(c, r, k);
            }
        }
    }
    m.width = MW;
    m.height = MH;
    m.rgb = map_rgb;
    return m;
}

static void check_rgb(gr_vec3 got, double r, double g, double b, double tol)
{
    gr_test_assert_near((double)got.x, r, tol);
    gr_test_assert_near((double)got.y, g, tol);
    gr_test_assert_near((double)got.z, b, tol);
}

static void test_lookup_centres(void **state)
{
    gr_envmap m = make_map();
    int c, r;
    (void)state;
    for (r = 0; r < MH; r++) {
        for (c = 0; c < MW; c++) {
            gr_vec3 d = dir_of_uv((c + 0.5) / MW, (r + 0.5) / MH);
            gr_vec3 got = gr_envmap_lookup(&m, d);
            check_rgb(got, tex(c, r, 0), tex(c, r, 1), tex(c, r, 2), 2e-3);
            /* Non-unit directions are normalised. */
            got = gr_envmap_lookup(&m, gr_v3_scale(d, 37.0f));
            check_rgb(got, tex(c, r, 0), tex(c, r, 1), tex(c, r, 2), 2e-3);
        }
    }
}

static void test_lookup_bilinear(void **state)
{
    gr_envmap m = make_map();
    int c, r, k;
    (void)state;
    for (r = 0; r + 1 < MH; r++) {
        for (c = 0; c + 1 < MW; c++) {
            double want[3], wantv[3], want4[3];
            gr_vec3 gu = gr_envmap_lookup(&m, dir_of_uv((c + 1.0) / MW, (r + 0.5) / MH));
            gr_vec3 gv = gr_envmap_lookup(&m, dir_of_uv((c + 0.5) / MW, (r + 1.0) / MH));
            gr_vec3 g4 = gr_envmap_lookup(&m, dir_of_uv((c + 1.0) / MW, (r + 1.0) / MH));
            for (k = 0; k < 3; k++) {
                want[k] = 0.5 * (tex(c, r, k) + tex(c + 1, r, k));
                wantv[k] = 0.5 * (tex(c, r, k) + tex(c, r + 1, k));
                want4[k] = 0.25 * (tex(c, r, k) + tex(c + 1, r, k) + tex(c, r + 1, k) + tex(c + 1, r + 1, k));
            }
            check_rgb(gu, want[0], want[1], want[2], 2e-3);
            check_rgb(gv, wantv[0], wantv[1], wantv[2], 2e-3);
            check_rgb(g4, want4[0], want4[1], want4[2], 2e-3);
        }
    }
    /* A quarter of the way: weights 3/4, 1/4. */
    {
        gr_vec3 g = gr_envmap_lookup(&m, dir_of_uv((2.5 + 0.25) / MW, 1.5 / MH));
        gr_test_assert_near((double)g.x, 0.75 * tex(2, 1, 0) + 0.25 * tex(3, 1, 0), 2e-3);
    }
}

static void test_lookup_wrap_and_clamp(void **state)
{
    gr_envmap m = make_map();
    int r, k;
    (void)state;
    for (r = 0; r < MH; r++) {
        double v = (r + 0.5) / MH;
        /* The seam (u = 0 = 1) is halfway between the last and first column. */
        gr_vec3 seam = gr_envmap_lookup(&m, dir_of_uv(0.0, v));
        gr_vec3 a = gr_envmap_lookup(&m, dir_of_uv(1e-4, v));
        gr_vec3 b = gr_envmap_lookup(&m, dir_of_uv(1.0 - 1e-4, v));
        gr_vec3 plus_z = gr_envmap_lookup(&m, dir_of_uv(1.0, v));
        for (k = 0; k < 3; k++) {
            double want = 0.5 * (tex(0, r, k) + tex(MW - 1, r, k));
            float *ps = &seam.x, *pa = &a.x, *pb = &b.x, *pz = &plus_z.x;
            gr_test_assert_near((double)ps[k], want, 2e-3);
            gr_test_assert_near((double)pz[k], want, 2e-3);
            /* Continuous across it: 1e-4 in u is 8e-4 texels here, and the
             * columns either side differ by 70, so each side is within
             * 0.056 of the seam value. */
            gr_test_assert_near((double)pa[k], (double)ps[k], 0.06);
            gr_test_assert_near((double)pb[k], (double)ps[k], 0.06);
        }
    }
    /* Rows clamp: above the first row's centre and at the zenith the value
     * is row 0's, below the last row's centre it is the last row's. */
    {
        gr_vec3 g = gr_envmap_lookup(&m, dir_of_uv(2.5 / MW, 0.05 / MH));
        check_rgb(g, tex(2, 0, 0), tex(2, 0, 1), tex(2, 0, 2), 2e-3);
        g = gr_envmap_lookup(&m, dir_of_uv(5.5 / MW, (MH - 0.1) / MH));
        check_rgb(g, tex(5, MH - 1, 0), tex(5, MH - 1, 1), tex(5, MH - 1, 2), 2e-3);
        g = gr_envmap_lookup(&m, gr_v3(0.0f, 1.0f, 0.0f));
        assert_true(g.x >= (float)tex(0, 0, 0) && g.x <= (float)tex(MW - 1, 0, 0));
        g = gr_envmap_lookup(&m, gr_v3(0.0f, -1.0f, 0.0f));
        assert_true(g.x >= (float)tex(0, MH - 1, 0) && g.x <= (float)tex(MW - 1, MH - 1, 0));
    }
    /* Zero, NaN and infinite directions, and empty maps, give black. */
    {
        gr_envmap e = m;
        check_rgb(gr_envmap_lookup(&m, gr_v3(0.0f, 0.0f, 0.0f)), 0.0, 0.0, 0.0, 0.0);
        check_rgb(gr_envmap_lookup(&m, gr_v3((float)NAN, 1.0f, 0.0f)), 0.0, 0.0, 0.0, 0.0);
        check_rgb(gr_envmap_lookup(&m, gr_v3((float)INFINITY, 1.0f, 0.0f)), 0.0, 0.0, 0.0, 0.0);
        check_rgb(gr_envmap_lookup(NULL, gr_v3(0.0f, 1.0f, 0.0f)), 0.0, 0.0, 0.0, 0.0);
        e.width = 0;
        check_rgb(gr_envmap_lookup(&e, gr_v3(0.0f, 1.0f, 0.0f)), 0.0, 0.0, 0.0, 0.0);
    }
    /* A 1 x 1 map is constant. */
    {
        float one[3] = { 0.25f, 0.5f, 2.0f };
        gr_envmap e;
        int i;
        e.width = 1;
        e.height = 1;
        e.rgb = one;
        for (i = 0; i < 50; i++) {
            gr_vec3 g = gr_envmap_lookup(&e, gr_test_unit(cos(i * 0.3), sin(i * 0.7), sin(i * 0.3)));
            check_rgb(g, 0.25, 0.5, 2.0, 1e-6);
        }
    }
}

/* ---- the analytic sky: a reference in double ------------------------------ */

/* Preetham, Shirley, Smits 1999, Appendix 2, typed in again for the test. */
static void ref_coeffs(double T, double c[3][5])
{
    static const double k[3][5][2] = {
        { { 0.1787, -1.4630 }, { -0.3554, 0.4275 }, { -0.0227, 5.3251 }, { 0.1206, -2.5771 }, { -0.0670, 0.3703 } },
        { { -0.0193, -0.2592 }, { -0.0665, 0.0008 }, { -0.0004, 0.2125 }, { -0.0641, -0.8989 }, { -0.0033, 0.0452 } },
        { { -0.0167, -0.2608 }, { -0.0950, 0.0092 }, { -0.0079, 0.2102 }, { -0.0441, -1.6537 }, { -0.0109, 0.0529 } },
    };
    int i, j;
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 5; j++) {
            c[i][j] = k[i][j][0] * T + k[i][j][1];
        }
    }
}

static double ref_perez(const double *c, double theta, double gamma)
{
    return (1.0 + c[0] * exp(c[1] / cos(theta))) * (1.0 + c[2] * exp(c[3] * gamma) + c[4] * cos(gamma) * cos(gamma));
}

/* Zenith Y (kcd/m^2), x, y. */
static void ref_zenith(double T, double ts, double z[3])
{
    double chi = (4.0 / 9.0 - T / 120.0) * (PI - 2.0 * ts);
    double t2 = ts * ts, t3 = t2 * ts;
    z[0] = (4.0453 * T - 4.9710) * tan(chi) - 0.2155 * T + 2.4192;
    z[1] = T * T * (0.00166 * t3 - 0.00375 * t2 + 0.00209 * ts)
           + T * (-0.02903 * t3 + 0.06377 * t2 - 0.03202 * ts + 0.00394)
           + (0.11693 * t3 - 0.21196 * t2 + 0.06052 * ts + 0.25886);
    z[2] = T * T * (0.00275 * t3 - 0.00610 * t2 + 0.00317 * ts)
           + T * (-0.04214 * t3 + 0.08970 * t2 - 0.04153 * ts + 0.00516)
           + (0.15346 * t3 - 0.26756 * t2 + 0.06670 * ts + 0.26688);
}

/* xyY (Y already in the scene's unit) -> linear sRGB (IEC 61966-2-1). */
static void ref_rgb(double x, double y, double Y, double rgb[3])
{
    double X = x * Y / y, Z = (1.0 - x - y) * Y / y;
    rgb[0] = 3.2406 * X - 1.5372 * Y - 0.4986 * Z;
    rgb[1] = -0.9689 * X + 1.8758 * Y + 0.0415 * Z;
    rgb[2] = 0.0557 * X - 0.2040 * Y + 1.0570 * Z;
}

/* The sky radiance for a sun above the horizon and a view direction
 * above it, intensity 1. */
static void ref_sky(double T, gr_vec3 sun, gr_vec3 d, double rgb[3])
{
    double c[3][5], z[3], v[3];
    double ts = acos((double)sun.y), th = acos((double)d.y);
    double cg = (double)sun.x * (double)d.x + (double)sun.y * (double)d.y + (double)sun.z * (double)d.z;
    double g = acos(cg > 1.0 ? 1.0 : cg);
    int k;
    ref_coeffs(T, c);
    ref_zenith(T, ts, z);
    for (k = 0; k < 3; k++) {
        v[k] = z[k] * ref_perez(c[k], th, g) / ref_perez(c[k], 0.0, ts);
    }
    ref_rgb(v[1], v[2], v[0] / 10.0, rgb);
}

static gr_sun_desc sun_at(double elev_deg, double azim_deg)
{
    gr_sun_desc s;
    double e = elev_deg * PI / 180.0, a = azim_deg * PI / 180.0;
    memset(&s, 0, sizeof s);
    /* The scene.h convention: (cos e sin a, sin e, -cos e cos a). */
    s.direction = gr_v3((float)(cos(e) * sin(a)), (float)sin(e), (float)(-cos(e) * cos(a)));
    s.elevation = (float)elev_deg;
    s.azimuth = (float)azim_deg;
    s.from_angles = 1;
    s.radiance = gr_v3(1.0f, 1.0f, 1.0f);
    s.angular_radius = 0.265f;
    return s;
}

static gr_sky_desc analytic(double T, double intensity)
{
    gr_sky_desc d;
    memset(&d, 0, sizeof d);
    d.kind = GR_SKY_ANALYTIC;
    d.turbidity = (float)T;
    d.intensity = (float)intensity;
    return d;
}

static void test_preetham_zenith(void **state)
{
    const double Ts[] = { 1.7, 2.5, 4.0, 10.0 };
    const double elevs[] = { 0.0, 5.0, 30.0, 45.0, 70.0, 90.0 };
    size_t i, j;
    (void)state;
    for (i = 0; i < sizeof Ts / sizeof Ts[0]; i++) {
        for (j = 0; j < sizeof elevs / sizeof elevs[0]; j++) {
            gr_sky sky;
            gr_error err;
            gr_sky_desc d = analytic(Ts[i], 1.0);
            gr_sun_desc s = sun_at(elevs[j], 30.0);
            double z[3], rgb[3], lum;
            gr_vec3 got;
            assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, &err), GR_OK);
            ref_zenith(Ts[i], acos((double)sky.sun_dir.y), z);
            assert_rel((double)sky.zenith[0], z[0], 1e-4);
            assert_rel((double)sky.zenith[1], z[1], 1e-4);
            assert_rel((double)sky.zenith[2], z[2], 1e-4);
            got = gr_sky_radiance(&sky, gr_v3(0.0f, 1.0f, 0.0f));
            ref_rgb(z[1], z[2], z[0] / 10.0, rgb);
            assert_rel((double)got.x, rgb[0], 1e-3);
            assert_rel((double)got.y, rgb[1], 1e-3);
            assert_rel((double)got.z, rgb[2], 1e-3);
            /* The Rec. 709 luminance of the output is Y / 10. */
            lum = 0.2126 * (double)got.x + 0.7152 * (double)got.y + 0.0722 * (double)got.z;
            assert_rel(lum, z[0] / 10.0, 2e-3);
        }
    }
    /* Order of magnitude of the unit: a clear sky is 0.1 .. 1. */
    {
        gr_sky sky;
        gr_sky_desc d = analytic(2.5, 1.0);
        gr_sun_desc s = sun_at(45.0, 0.0);
        double lum;
        gr_vec3 got;
        assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, NULL), GR_OK);
        got = gr_sky_radiance(&sky, gr_v3(0.0f, 1.0f, 0.0f));
        lum = 0.2126 * (double)got.x + 0.7152 * (double)got.y + 0.0722 * (double)got.z;
        assert_true(lum > 0.1 && lum < 1.0);
    }
}

static void test_preetham_everywhere(void **state)
{
    const double Ts[] = { 2.0, 3.0, 6.0 };
    size_t i;
    int a, e;
    (void)state;
    for (i = 0; i < sizeof Ts / sizeof Ts[0]; i++) {
        gr_sky sky;
        gr_sky_desc d = analytic(Ts[i], 1.0);
        gr_sun_desc s = sun_at(20.0 + 15.0 * (double)i, 100.0 * (double)i);
        assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, NULL), GR_OK);
        for (e = 2; e < 90; e += 8) {
            for (a = 0; a < 360; a += 20) {
                double el = e * PI / 180.0, az = a * PI / 180.0, rgb[3];
                gr_vec3 dir = gr_test_unit(cos(el) * sin(az), sin(el), -cos(el) * cos(az));
                gr_vec3 got = gr_sky_radiance(&sky, dir);
                ref_sky(Ts[i], sky.sun_dir, dir, rgb);
                /* float through exp/acos near the sun: a loose 5e-3. */
                assert_rel((double)got.x, rgb[0] > 0.0 ? rgb[0] : 0.0, 5e-3);
                assert_rel((double)got.y, rgb[1] > 0.0 ? rgb[1] : 0.0, 5e-3);
                assert_rel((double)got.z, rgb[2] > 0.0 ? rgb[2] : 0.0, 5e-3);
            }
        }
    }
}

static double lum_of(gr_vec3 c) { return 0.2126 * (double)c.x + 0.7152 * (double)c.y + 0.0722 * (double)c.z; }

static void test_preetham_shape(void **state)
{
    gr_sky sky;
    gr_sky_desc d = analytic(2.5, 1.0);
    gr_sun_desc s = sun_at(35.0, 60.0);
    int a, e;
    (void)state;
    assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, NULL), GR_OK);
    /* Symmetric about the sun's vertical plane: azimuth 60 +- da. */
    for (e = 0; e <= 90; e += 10) {
        for (a = 5; a < 180; a += 25) {
            double el = e * PI / 180.0, a1 = (60.0 + a) * PI / 180.0, a2 = (60.0 - a) * PI / 180.0;
            gr_vec3 p = gr_sky_radiance(&sky, gr_test_unit(cos(el) * sin(a1), sin(el), -cos(el) * cos(a1)));
            gr_vec3 q = gr_sky_radiance(&sky, gr_test_unit(cos(el) * sin(a2), sin(el), -cos(el) * cos(a2)));
            assert_rel((double)p.x, (double)q.x, 1e-4);
            assert_rel((double)p.y, (double)q.y, 1e-4);
            assert_rel((double)p.z, (double)q.z, 1e-4);
        }
    }
    /* Brighter near the sun than 90 degrees away, and than the zenith. */
    {
        gr_vec3 near_sun = gr_sky_radiance(&sky, sun_at(40.0, 60.0).direction);
        gr_vec3 away = gr_sky_radiance(&sky, sun_at(35.0, 150.0).direction);
        gr_vec3 zen = gr_sky_radiance(&sky, gr_v3(0.0f, 1.0f, 0.0f));
        assert_true(lum_of(near_sun) > 2.0 * lum_of(away));
        assert_true(lum_of(near_sun) > lum_of(zen));
    }
    /* High sun: a blue zenith. */
    {
        gr_sun_desc hs = sun_at(60.0, 0.0);
        gr_vec3 zen;
        assert_int_equal(gr_sky_init(&sky, &d, &hs, NULL, NULL), GR_OK);
        zen = gr_sky_radiance(&sky, gr_v3(0.0f, 1.0f, 0.0f));
        assert_true(zen.z > zen.x);
        assert_true(zen.z > zen.y);
    }
    /* Intensity scales linearly. */
    {
        gr_sky s2;
        gr_sky_desc d2 = analytic(2.5, 2.0);
        gr_vec3 p, q, dir = gr_test_unit(0.3, 0.5, -0.8);
        assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, NULL), GR_OK);
        assert_int_equal(gr_sky_init(&s2, &d2, &s, NULL, NULL), GR_OK);
        p = gr_sky_radiance(&sky, dir);
        q = gr_sky_radiance(&s2, dir);
        assert_rel((double)q.x, 2.0 * (double)p.x, 1e-6);
        assert_rel((double)q.z, 2.0 * (double)p.z, 1e-6);
    }
}

static void test_preetham_horizon_rules(void **state)
{
    gr_sky sky, flat;
    gr_sky_desc d = analytic(3.0, 1.0);
    gr_sun_desc s = sun_at(25.0, -40.0);
    int a;
    (void)state;
    assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, NULL), GR_OK);
    /* Below the horizon: half the horizon at the same azimuth. */
    for (a = 0; a < 360; a += 30) {
        double az = a * PI / 180.0;
        gr_vec3 h = gr_sky_radiance(&sky, gr_v3((float)sin(az), 0.0f, (float)-cos(az)));
        gr_vec3 b = gr_sky_radiance(&sky, gr_test_unit(sin(az), -0.7, -cos(az)));
        gr_vec3 b2 = gr_sky_radiance(&sky, gr_test_unit(sin(az), -0.01, -cos(az)));
        assert_true(gr_isfinitef(h.x) && h.x > 0.0f);
        assert_rel((double)b.x, 0.5 * (double)h.x, 1e-5);
        assert_rel((double)b.y, 0.5 * (double)h.y, 1e-5);
        assert_rel((double)b.z, 0.5 * (double)h.z, 1e-5);
        assert_rel((double)b2.z, 0.5 * (double)h.z, 1e-5);
    }
    /* Straight down is defined too. */
    {
        gr_vec3 down = gr_sky_radiance(&sky, gr_v3(0.0f, -1.0f, 0.0f));
        assert_true(gr_isfinitef(down.x) && down.x >= 0.0f);
    }
    /* The horizon is the limit from above. */
    {
        gr_vec3 h = gr_sky_radiance(&sky, gr_v3(1.0f, 0.0f, 0.0f));
        gr_vec3 up = gr_sky_radiance(&sky, gr_test_unit(1.0, 1e-4, 0.0));
        assert_rel((double)up.y, (double)h.y, 1e-3);
    }
    /* A sun below the horizon is modelled as a sun on it. */
    {
        gr_sun_desc below = sun_at(-12.0, -40.0), on = sun_at(0.0, -40.0);
        gr_vec3 p, q;
        assert_int_equal(gr_sky_init(&sky, &d, &below, NULL, NULL), GR_OK);
        assert_int_equal(gr_sky_init(&flat, &d, &on, NULL, NULL), GR_OK);
        gr_test_assert_near((double)sky.model_sun.y, 0.0, 0.0);
        for (a = 0; a < 360; a += 45) {
            double az = a * PI / 180.0;
            gr_vec3 dir = gr_test_unit(sin(az), 0.4, -cos(az));
            p = gr_sky_radiance(&sky, dir);
            q = gr_sky_radiance(&flat, dir);
            assert_rel((double)p.x, (double)q.x, 1e-5);
            assert_rel((double)p.z, (double)q.z, 1e-5);
        }
        /* sun_dir keeps the real direction. */
        assert_true(sky.sun_dir.y < 0.0f);
    }
    /* Zero and NaN directions: black. */
    {
        gr_vec3 z = gr_sky_radiance(&sky, gr_v3(0.0f, 0.0f, 0.0f));
        gr_vec3 n = gr_sky_radiance(&sky, gr_v3((float)NAN, 1.0f, 0.0f));
        assert_true(z.x == 0.0f && z.y == 0.0f && z.z == 0.0f);
        assert_true(n.x == 0.0f && n.y == 0.0f && n.z == 0.0f);
    }
    /* Finite and non-negative everywhere, for every valid turbidity. */
    {
        const double Ts[] = { 1.7, 2.5, 10.0 }, elevs[] = { -5.0, 0.0, 0.5, 10.0, 89.0, 90.0 };
        size_t i, j;
        int e;
        for (i = 0; i < 3; i++) {
            for (j = 0; j < sizeof elevs / sizeof elevs[0]; j++) {
                gr_sky_desc dd = analytic(Ts[i], 1.0);
                gr_sun_desc ss = sun_at(elevs[j], 10.0);
                assert_int_equal(gr_sky_init(&sky, &dd, &ss, NULL, NULL), GR_OK);
                for (e = -90; e <= 90; e += 6) {
                    for (a = 0; a < 360; a += 15) {
                        double el = e * PI / 180.0, az = a * PI / 180.0;
                        gr_vec3 c = gr_sky_radiance(&sky, gr_test_unit(cos(el) * sin(az), sin(el), -cos(el) * cos(az)));
                        assert_true(gr_isfinitef(c.x) && gr_isfinitef(c.y) && gr_isfinitef(c.z));
                        assert_true(c.x >= 0.0f && c.y >= 0.0f && c.z >= 0.0f);
                    }
                }
                /* Straight at the sun too. */
                {
                    gr_vec3 c = gr_sky_radiance(&sky, sky.model_sun);
                    assert_true(gr_isfinitef(c.x) && c.x > 0.0f);
                }
            }
        }
    }
}

/* ---- constant and env map skies, errors ------------------------------------ */

static void test_other_skies_and_errors(void **state)
{
    gr_sky sky;
    gr_error err;
    gr_sky_desc d;
    gr_sun_desc s = sun_at(30.0, 0.0);
    gr_envmap m = make_map();
    gr_vec3 c, dir = dir_of_uv(2.5 / MW, 1.5 / MH);
    (void)state;

    memset(&d, 0, sizeof d);
    d.kind = GR_SKY_CONSTANT;
    d.color = gr_v3(0.1f, 0.2f, 0.3f);
    d.intensity = 5.0f; /* not used by a constant sky */
    assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, &err), GR_OK);
    c = gr_sky_radiance(&sky, gr_v3(0.0f, -1.0f, 0.0f));
    assert_true(c.x == 0.1f && c.y == 0.2f && c.z == 0.3f);
    c = gr_sky_radiance(&sky, gr_test_unit(1.0, 2.0, 3.0));
    assert_true(c.x == 0.1f && c.y == 0.2f && c.z == 0.3f);

    d.kind = GR_SKY_ENVMAP;
    d.intensity = 2.0f;
    assert_int_equal(gr_sky_init(&sky, &d, &s, &m, &err), GR_OK);
    c = gr_sky_radiance(&sky, dir);
    gr_test_assert_near((double)c.x, 2.0 * tex(2, 1, 0), 4e-3);
    gr_test_assert_near((double)c.z, 2.0 * tex(2, 1, 2), 4e-3);

    /* Errors name the key. */
    memset(&err, 0, sizeof err);
    assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "sky.envmap"));
    d.intensity = -1.0f;
    assert_int_equal(gr_sky_init(&sky, &d, &s, &m, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "sky.intensity"));
    d = analytic(1.0, 1.0);
    assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "sky.turbidity"));
    d = analytic(11.0, 1.0);
    assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, &err), GR_EINVAL);
    d = analytic((double)NAN, 1.0);
    assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, NULL), GR_EINVAL);
    d = analytic(2.5, (double)NAN);
    assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "sky.intensity"));
    d = analytic(2.5, 1.0);
    s.direction = gr_v3(0.0f, 0.0f, 0.0f);
    assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "sun.direction"));
    s = sun_at(30.0, 0.0);
    memset(&d, 0, sizeof d);
    d.kind = GR_SKY_CONSTANT;
    d.color = gr_v3(0.1f, -0.2f, 0.3f);
    assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "sky.color"));
    /* A failed init leaves *sky alone. */
    {
        gr_sky before;
        memset(&before, 0x5a, sizeof before);
        sky = before;
        assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, NULL), GR_EINVAL);
        assert_memory_equal(&sky, &before, sizeof sky);
    }
    /* The sun direction is stored unit. */
    s.direction = gr_v3(0.0f, 3.0f, 4.0f);
    d = analytic(2.5, 1.0);
    assert_int_equal(gr_sky_init(&sky, &d, &s, NULL, NULL), GR_OK);
    gr_test_assert_near((double)sky.sun_dir.y, 0.6, 1e-7);
    gr_test_assert_near((double)sky.sun_dir.z, 0.8, 1e-7);
}

/* ---- the sun ------------------------------------------------------------- */

/* Integrates the disc radiance over the sphere cap of 1.5 r about the sun
 * (midpoint rule in theta, phi about the sun axis), in double. */
static double integrate_disc(const gr_sun *sun, double r_rad, int channel)
{
    const int NT = 3000, NP = 48;
    gr_vec3 s = sun->dir, e1, e2;
    double sum = 0.0, tmax = 1.5 * r_rad, dt = tmax / NT, dp = 2.0 * PI / NP;
    int i, j;
    e1 = fabs((double)s.y) < 0.9 ? gr_v3_cross(s, gr_v3(0.0f, 1.0f, 0.0f)) : gr_v3_cross(s, gr_v3(1.0f, 0.0f, 0.0f));
    e1 = gr_v3_normalize(e1);
    e2 = gr_v3_cross(s, e1);
    for (i = 0; i < NT; i++) {
        double t = (i + 0.5) * dt;
        for (j = 0; j < NP; j++) {
            double p = (j + 0.5) * dp;
            double a = cos(t), b = sin(t) * cos(p), c = sin(t) * sin(p);
            gr_vec3 d = gr_v3((float)(a * (double)s.x + b * (double)e1.x + c * (double)e2.x),
                              (float)(a * (double)s.y + b * (double)e1.y + c * (double)e2.y),
                              (float)(a * (double)s.z + b * (double)e1.z + c * (double)e2.z));
            gr_vec3 L = gr_sun_radiance(sun, d);
            const float *pl = &L.x;
            sum += (double)pl[channel] * sin(t) * dt * dp;
        }
    }
    return sum;
}

static void test_sun_disc(void **state)
{
    const double radii[] = { 0.265, 1.0, 5.0 };
    size_t i;
    (void)state;
    for (i = 0; i < sizeof radii / sizeof radii[0]; i++) {
        gr_sun sun;
        gr_sun_desc d = sun_at(40.0, 25.0);
        double r = radii[i] * PI / 180.0, omega = 2.0 * PI * (1.0 - cos(r));
        d.radiance = gr_v3(3.0f, 2.0f, 1.0f);
        d.angular_radius = (float)radii[i];
        gr_sun_init(&sun, &d);
        assert_true(sun.irradiance.x == 3.0f && sun.irradiance.z == 1.0f);
        assert_rel((double)sun.cos_radius, cos(r), 1e-7);
        assert_rel((double)sun.radiance.x, 3.0 / omega, 1e-4);
        assert_rel((double)sun.radiance.z, 1.0 / omega, 1e-4);
        /* Centre in, far outside out. */
        assert_true(gr_sun_radiance(&sun, sun.dir).y == sun.radiance.y);
        assert_true(gr_sun_radiance(&sun, gr_test_unit(0.0, 1.0, 0.0)).y == 0.0f);
        /* The radiance integrated over the disc is the irradiance. */
        assert_rel(integrate_disc(&sun, r, 0), 3.0, radii[i] < 0.5 ? 2e-2 : 5e-3);
        assert_rel(integrate_disc(&sun, r, 2), 1.0, radii[i] < 0.5 ? 2e-2 : 5e-3);
    }
}

static void test_sun_delta(void **state)
{
    gr_sun sun;
    gr_sun_desc d = sun_at(50.0, 0.0);
    gr_vec3 L;
    (void)state;
    d.radiance = gr_v3(5.0f, 5.0f, 5.0f);
    d.angular_radius = 0.0f;
    gr_sun_init(&sun, &d);
    assert_true(sun.cos_radius == 1.0f);
    assert_true(sun.radiance.x == 0.0f && sun.radiance.y == 0.0f && sun.radiance.z == 0.0f);
    assert_true(sun.irradiance.x == 5.0f);
    L = gr_sun_radiance(&sun, sun.dir);
    assert_true(L.x == 0.0f && L.y == 0.0f && L.z == 0.0f);
    gr_test_assert_near(sqrt((double)gr_v3_dot(sun.dir, sun.dir)), 1.0, 1e-7);
    /* Radii too small to resolve in float and NaN are deltas too. */
    d.angular_radius = 1e-6f;
    gr_sun_init(&sun, &d);
    assert_true(sun.cos_radius == 1.0f && sun.radiance.x == 0.0f);
    d.angular_radius = (float)NAN;
    gr_sun_init(&sun, &d);
    assert_true(sun.cos_radius == 1.0f && sun.radiance.x == 0.0f);
    L = gr_sun_radiance(&sun, sun.dir);
    assert_true(L.x == 0.0f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_uv_axes),
        cmocka_unit_test(test_lookup_centres),
        cmocka_unit_test(test_lookup_bilinear),
        cmocka_unit_test(test_lookup_wrap_and_clamp),
        cmocka_unit_test(test_preetham_zenith),
        cmocka_unit_test(test_preetham_everywhere),
        cmocka_unit_test(test_preetham_shape),
        cmocka_unit_test(test_preetham_horizon_rules),
        cmocka_unit_test(test_other_skies_and_errors),
        cmocka_unit_test(test_sun_disc),
        cmocka_unit_test(test_sun_delta),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
