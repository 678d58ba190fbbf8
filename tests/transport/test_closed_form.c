/*
 * test_closed_form.c - closed forms as oracles (issue 16, item 2): the four
 * transmitted parts of a water pixel in open water, derived here in double
 * from the model of docs/transport.md with this file's own Fresnel, Snell
 * and Henyey-Greenstein (never the library's optics), against which both
 * the reference integrator and the fast path are measured.
 *
 * The scene: no occluder, the flat surface, the physical interface (the
 * default), the scene's default water (Jerlov IB sigma_a, sigma_s; ior
 * 1.34) with g = 0 or 0.9, floor depth D = 1, 5 or 20 m, the default floor
 * albedo. Two lightings: (A) a constant sky of radiance L, the sun's
 * irradiance 0; (B) a sun, a black sky. Notation (every cosine positive):
 *   n           the water's index;
 *   d           the view direction (down), c_v = -d.y its cosine in the air;
 *   mu_v        cos of the refracted view, mu_v = sqrt(1 - (1 - c_v^2) / n^2),
 *               w_v = (d.x / n, -mu_v, d.z / n) (Snell on the horizontal
 *               part);
 *   T(c)        1 - R(c), R the unpolarised Fresnel reflectance of a ray
 *               from the air (index 1) at incidence cosine c into index n;
 *               by reciprocity the same for the ray leaving the water whose
 *               refracted cosine is c;
 *   X_v         T(c_v) / n^2, the exit factor: radiance leaving the water
 *               shrinks by 1/n^2 (physical form);
 *   f_r         albedo / pi, the floor;
 *   a, mu_a     an air direction toward the sky and its cosine; its water
 *               direction w = (a.x / n, mu_w, a.z / n),
 *               mu_w = sqrt(1 - (1 - mu_a^2) / n^2); dw_w = dw_a mu_a /
 *               (n^2 mu_w);
 *   rho(c)      HG, (1 - g^2) / (4 pi (1 + g^2 - 2 g c)^{3/2}), of the
 *               cosine between the propagation directions: light going down
 *               along -w scattered up along -w_v toward the eye, so
 *               c = (-w) . (-w_v) = w . w_v;
 *   E_s, c_s    the sun's irradiance normal to its beam in the air (the
 *               scene's sun.radiance: gr_sun_init stores it as the sun's
 *               irradiance whatever its angular radius) and the cosine of
 *               its elevation's complement; mu_s its refracted cosine and
 *               w_s its refracted direction (toward the sun);
 *   E_s'        E_s T(c_s) c_s / mu_s, its irradiance normal to the
 *               refracted beam (the beam narrows by c_s / mu_s).
 * The view ray meets the floor after D / mu_v; a point at distance l along
 * it lies at depth l mu_v and its path to the surface along w is
 * l mu_v / mu_w long.
 *
 *  1. floor, sky: f_r X_v e^{-sigma_t D / mu_v} E_sky with the floor's
 *     irradiance E_sky = integral over the water's window of L T n^2
 *     e^{-sigma_t D / mu_w} mu_w dw_w (T at the entry point, n^2 as
 *     radiance enters the denser medium); with the Jacobian the n^2 cancels:
 *       E_sky = 2 pi L integral_0^1 T(mu_a) e^{-sigma_t D / mu_w(mu_a)} mu_a dmu_a,
 *     analytic on [0, 1] (mu_w >= sqrt(1 - 1/n^2)), so Gauss-Legendre.
 *  2. floor, sun: f_r X_v e^{-sigma_t D / mu_v} E_s' mu_s e^{-sigma_t D / mu_s}
 *     (the refracted beam on the horizontal floor, after D / mu_s of water).
 *  3. scattering, sky: X_v sigma_s integral over the window of L T n^2
 *     rho(w . w_v) [integral_0^{D/mu_v} e^{-sigma_t l} e^{-sigma_t l mu_v / mu_w} dl] dw_w;
 *     the inner integral is (1 - e^{-k D / mu_v}) / k, k = sigma_t (1 + mu_v / mu_w);
 *     over the air's hemisphere in (theta_a, phi) the n^2 cancels again:
 *       X_v sigma_s L integral T(cos theta_a) (cos theta_a / mu_w) rho(w . w_v)
 *         (1 - e^{-k D / mu_v}) / k  sin theta_a dtheta_a dphi,
 *     analytic in theta_a on [0, pi/2] (Gauss-Legendre; in cos theta_a the
 *     sin theta_a in w has a square-root end point) and periodic in phi
 *     (the trapezoid rule converges geometrically).
 *  4. scattering, sun: the same with the one direction w_s instead of the
 *     window: a point at distance l receives E_s' e^{-sigma_t l mu_v / mu_s}
 *     and sends sigma_s rho(w_s . w_v) of it toward the eye, attenuated by
 *     e^{-sigma_t l} on the way back, so
 *       X_v sigma_s E_s' rho(w_s . w_v) (1 - e^{-k D / mu_v}) / k,
 *     k = sigma_t (1 + mu_v / mu_s).
 * Every quadrature is checked by doubling its nodes.
 *
 * What is asserted: the reference (gr_transport_reference at REF_SPP,
 * averaged over REF_KEYS pixel keys) within 1 % of every part; the fast
 * path's sun parts within 2e-4 (they integrate the exponentials exactly)
 * and its sky parts within 2 % (the target). Every case's values
 * and errors are printed before any assertion, so a failure shows them
 * all.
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

#include "grotto/transport.h"
#include "gr_test.h"

#define PI 3.14159265358979323846

#define N_DEPTH 3
#define N_G 2
#define N_VIEW 3
#define N_CASE (N_DEPTH * N_G * N_VIEW)
#define REF_SPP 65536
#define REF_KEYS 4
#define LEVELS 8 /* the volume grid's depth levels (the paper's 8) */
#define GL_MAX 256

enum { FLOOR_SKY, FLOOR_SUN, SCAT_SKY, SCAT_SUN, N_PART };

static const char *const part_name[N_PART] = {"floor-sky", "floor-sun", "scat-sky", "scat-sun"};
static const double depths[N_DEPTH] = {1.0, 5.0, 20.0};
static const double gs[N_G] = {0.0, 0.9};
/* degrees from the vertical, and the azimuth of the horizontal part */
static const double view_theta[N_VIEW] = {0.0, 30.0, 60.0};
static const double view_phi[N_VIEW] = {0.0, 40.0, 200.0};

/* ---- the oracle: optics and quadrature in double ---- */

/* Transmittance at the surface for the air-side cosine c (gr_test_fresnel:
 * the tests' own Fresnel equations, tests/support). */
static double trans(double c, double n) { return 1.0 - gr_test_fresnel(c, 1.0, n); }

/* Cosine of the refracted angle for the air-side cosine c. */
static double snell_cos(double c, double n) { return sqrt(1.0 - (1.0 - c * c) / (n * n)); }

static double hg(double c, double g)
{
    return (1.0 - g * g) / (4.0 * PI * pow(1.0 + g * g - 2.0 * g * c, 1.5));
}

/* Gauss-Legendre nodes and weights on [a, b], n <= GL_MAX: Newton on
 * P_n from the usual first guess, to rounding. */
static void gauss_legendre(int n, double a, double b, double *x, double *w)
{
    int i = 0, it = 0, j = 0;
    for (i = 0; i < (n + 1) / 2; i++) {
        double z = cos(PI * ((double)i + 0.75) / ((double)n + 0.5)), pp = 1.0;
        for (it = 0; it < 100; it++) {
            double p0 = 1.0, p1 = z, dz;
            for (j = 2; j <= n; j++) {
                double p2 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p0) / (double)j;
                p0 = p1;
                p1 = p2;
            }
            pp = (double)n * (z * p1 - p0) / (z * z - 1.0);
            dz = p1 / pp;
            z -= dz;
            if (fabs(dz) < 1e-16) {
                break;
            }
        }
        x[i] = 0.5 * (a + b) - 0.5 * (b - a) * z;
        x[n - 1 - i] = 0.5 * (a + b) + 0.5 * (b - a) * z;
        w[i] = w[n - 1 - i] = (b - a) / ((1.0 - z * z) * pp * pp);
    }
}

static double chan(gr_vec3 v, int c) { return (double)((c == 0) ? v.x : (c == 1) ? v.y : v.z); }

/* What the oracle needs of a scene, in double. */
typedef struct optics {
    double n, depth, g;
    double st[3], ss[3], fr[3], sky[3], esun[3];
    double sun[3]; /* unit, toward the sun */
} optics;

static void optics_of(const gr_scene *s, optics *o)
{
    int c = 0;
    double l = 0;
    o->n = (double)s->water.ior;
    o->depth = (double)s->water.depth;
    o->g = (double)s->water.g;
    for (c = 0; c < 3; c++) {
        o->ss[c] = chan(s->water.sigma_s, c);
        o->st[c] = chan(s->water.sigma_a, c) + o->ss[c];
        o->fr[c] = chan(s->water.floor_albedo, c) / PI;
        o->sky[c] = chan(s->sky.color, c);
        /* sun.radiance is the irradiance normal to the beam (L^sun) */
        o->esun[c] = chan(s->sun.radiance, c);
    }
    o->sun[0] = (double)s->sun.direction.x;
    o->sun[1] = (double)s->sun.direction.y;
    o->sun[2] = (double)s->sun.direction.z;
    l = sqrt(o->sun[0] * o->sun[0] + o->sun[1] * o->sun[1] + o->sun[2] * o->sun[2]);
    o->sun[0] /= l;
    o->sun[1] /= l;
    o->sun[2] /= l;
}

/* The view's refraction: mu_v, w_v and X_v. */
static void view_of(const optics *o, const double d[3], double *mu_v, double wv[3], double *xv)
{
    double cv = -d[1];
    *mu_v = snell_cos(cv, o->n);
    wv[0] = d[0] / o->n;
    wv[1] = -*mu_v;
    wv[2] = d[2] / o->n;
    *xv = trans(cv, o->n) / (o->n * o->n);
}

/* 1. floor, sky, with an ng-node Gauss-Legendre rule in mu_a. */
static double cf_floor_sky(const optics *o, const double d[3], int c, int ng)
{
    static double x[GL_MAX], w[GL_MAX];
    double mu_v = 0, wv[3], xv = 0, e = 0;
    int i = 0;
    view_of(o, d, &mu_v, wv, &xv);
    gauss_legendre(ng, 0.0, 1.0, x, w);
    for (i = 0; i < ng; i++) {
        double mw = snell_cos(x[i], o->n);
        e += w[i] * trans(x[i], o->n) * exp(-o->st[c] * o->depth / mw) * x[i];
    }
    e *= 2.0 * PI * o->sky[c];
    return o->fr[c] * xv * exp(-o->st[c] * o->depth / mu_v) * e;
}

/* 2. floor, sun. */
static double cf_floor_sun(const optics *o, const double d[3], int c)
{
    double mu_v = 0, wv[3], xv = 0;
    double cs = o->sun[1], mu_s = snell_cos(cs, o->n);
    double es = o->esun[c] * trans(cs, o->n) * cs / mu_s; /* E_s' */
    view_of(o, d, &mu_v, wv, &xv);
    return o->fr[c] * xv * exp(-o->st[c] * o->depth / mu_v) * es * mu_s *
           exp(-o->st[c] * o->depth / mu_s);
}

/* The inner integral of the scattering parts: integral over [0, D / mu_v]
 * of e^{-sigma_t l (1 + mu_v / mu)}. */
static double inner(const optics *o, int c, double mu_v, double mu)
{
    double k = o->st[c] * (1.0 + mu_v / mu);
    return (1.0 - exp(-k * o->depth / mu_v)) / k;
}

/* 3. scattering, sky: nt Gauss-Legendre nodes in theta_a, np trapezoid
 * nodes in phi. */
static double cf_scat_sky(const optics *o, const double d[3], int c, int nt, int np)
{
    static double x[GL_MAX], w[GL_MAX];
    double mu_v = 0, wv[3], xv = 0, sum = 0;
    int i = 0, j = 0;
    view_of(o, d, &mu_v, wv, &xv);
    gauss_legendre(nt, 0.0, 0.5 * PI, x, w);
    for (i = 0; i < nt; i++) {
        double ca = cos(x[i]), sa = sin(x[i]);
        double mw = snell_cos(ca, o->n);
        double radial = trans(ca, o->n) * (ca / mw) * inner(o, c, mu_v, mw) * sa;
        double ring = 0;
        for (j = 0; j < np; j++) {
            double phi = 2.0 * PI * (double)j / (double)np;
            double ww[3] = {sa * cos(phi) / o->n, mw, sa * sin(phi) / o->n};
            ring += hg(ww[0] * wv[0] + ww[1] * wv[1] + ww[2] * wv[2], o->g);
        }
        sum += w[i] * radial * ring * (2.0 * PI / (double)np);
    }
    return xv * o->ss[c] * o->sky[c] * sum;
}

/* 4. scattering, sun. */
static double cf_scat_sun(const optics *o, const double d[3], int c)
{
    double mu_v = 0, wv[3], xv = 0;
    double cs = o->sun[1], mu_s = snell_cos(cs, o->n);
    double es = o->esun[c] * trans(cs, o->n) * cs / mu_s;
    double ws[3] = {o->sun[0] / o->n, mu_s, o->sun[2] / o->n};
    view_of(o, d, &mu_v, wv, &xv);
    return xv * o->ss[c] * es * hg(ws[0] * wv[0] + ws[1] * wv[1] + ws[2] * wv[2], o->g) *
           inner(o, c, mu_v, mu_s);
}

/* ---- the scenes ---- */

typedef struct world {
    gr_scene s;
    gr_mesh mesh; /* empty: open water */
    gr_sky sky;
    gr_transport tr;
    void *mem;
} world;

/* Lighting A (sky_lit = 1): a constant sky, the scene's default sky colour
 * as its radiance, the sun's irradiance 0. B: the sun (elevation 55, the
 * default, at azimuth 150 so that its direction has both horizontal
 * components; the default irradiance), a black sky. */
static void world_init(world *w, double depth, double g, int sky_lit, int levels)
{
    gr_error err;
    memset(w, 0, sizeof *w);
    gr_scene_default(&w->s);
    w->s.cave.builtin = 0;
    w->s.cave.none = 1;
    w->s.water.depth = (float)depth;
    w->s.water.g = (float)g;
    w->s.sky.kind = GR_SKY_CONSTANT;
    w->s.sun.direction = gr_sun_direction_from_angles(55.0f, 150.0f);
    if (sky_lit) {
        w->s.sun.radiance = gr_v3(0.0f, 0.0f, 0.0f);
    } else {
        w->s.sky.color = gr_v3(0.0f, 0.0f, 0.0f);
    }
    /* the paper's bands and rays; small grids, open water being uniform */
    w->s.render.sh_bands = 4;
    w->s.render.rays = 3072;
    w->s.render.floor_grid[0] = w->s.render.floor_grid[1] = 3;
    w->s.render.volume_grid[0] = w->s.render.volume_grid[1] = 3;
    w->s.render.volume_grid[2] = levels;
    w->s.render.extent_auto = 0;
    assert_int_equal(gr_sky_init(&w->sky, &w->s.sky, &w->s.sun, NULL, &err), GR_OK);
    gr_test_transport_init(&w->tr, &w->mem, &w->s, &w->mesh);
    assert_true(w->tr.physical);
    gr_transport_precompute(&w->tr, 0, gr_transport_points(&w->tr));
    gr_transport_set_sky(&w->tr, &w->sky);
}

static void world_free(world *w) { free(w->mem); }

/* View v: the float direction the library gets, and its double. */
static gr_vec3 view_dir(int v, double d[3])
{
    double t = view_theta[v] * PI / 180.0, p = view_phi[v] * PI / 180.0, l = 0;
    gr_vec3 f = gr_v3((float)(sin(t) * cos(p)), (float)-cos(t), (float)(sin(t) * sin(p)));
    d[0] = (double)f.x;
    d[1] = (double)f.y;
    d[2] = (double)f.z;
    l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    d[0] /= l;
    d[1] /= l;
    d[2] /= l;
    return f;
}

static gr_vec3 part_of(const gr_tr_parts *o, int part)
{
    switch (part) {
    case FLOOR_SKY:
        return o->floor_sky;
    case FLOOR_SUN:
        return o->floor_sun;
    case SCAT_SKY:
        return o->scat_sky;
    default:
        return o->scat_sun;
    }
}

/* ---- every case, computed once ---- */

typedef struct results {
    int done;
    double want[N_PART][N_CASE][3];
    double ref[N_PART][N_CASE][3];
    double fast[N_PART][N_CASE][3];
    /* the parts each lighting must leave dark (sun parts under A, sky parts
     * under B), largest magnitude seen, reference and fast */
    double dark_ref, dark_fast;
} results;

static results R;

static int case_index(int di, int gi, int v) { return (di * N_G + gi) * N_VIEW + v; }

static double rel(double got, double want) { return (got - want) / want; }

static void print_table(void)
{
    int part = 0, di = 0, gi = 0, v = 0, c = 0;
    print_message("closed form, reference (%d spp x %d keys) and fast path (bands 4, M 3072, "
                  "grids 3x3 and 3x3x%d, 32 steps); rel = (got - closed) / closed\n",
                  REF_SPP, REF_KEYS, LEVELS);
    print_message("%-9s %4s %3s %4s %2s %12s %12s %12s %9s %9s\n", "part", "D", "g", "view", "ch",
                  "closed", "reference", "fast", "rel ref", "rel fast");
    for (part = 0; part < N_PART; part++) {
        for (di = 0; di < N_DEPTH; di++) {
            for (gi = 0; gi < N_G; gi++) {
                for (v = 0; v < N_VIEW; v++) {
                    int k = case_index(di, gi, v);
                    for (c = 0; c < 3; c++) {
                        double want = R.want[part][k][c];
                        print_message("%-9s %4.0f %3.1f %4.0f %2c %12.6g %12.6g %12.6g %+8.3f%% "
                                      "%+8.3f%%\n",
                                      part_name[part], depths[di], gs[gi], view_theta[v], "RGB"[c],
                                      want, R.ref[part][k][c], R.fast[part][k][c],
                                      100.0 * rel(R.ref[part][k][c], want),
                                      100.0 * rel(R.fast[part][k][c], want));
                    }
                }
            }
        }
    }
}

static void compute(void)
{
    int di = 0, gi = 0, lit = 0, v = 0, c = 0, part = 0, key = 0;
    if (R.done) {
        return;
    }
    for (di = 0; di < N_DEPTH; di++) {
        for (gi = 0; gi < N_G; gi++) {
            for (lit = 0; lit < 2; lit++) {
                world *w = (world *)malloc(sizeof *w);
                optics o;
                assert_non_null(w);
                world_init(w, depths[di], gs[gi], lit == 0, LEVELS);
                optics_of(&w->s, &o);
                for (v = 0; v < N_VIEW; v++) {
                    int k = case_index(di, gi, v);
                    double d[3], ref[N_PART][3];
                    gr_vec3 df = view_dir(v, d);
                    gr_tr_parts f, r;
                    gr_transport_pixel(&w->tr, gr_v3(0.5f, 0.0f, -0.25f), df, NULL, NULL, &f);
                    memset(ref, 0, sizeof ref);
                    for (key = 0; key < REF_KEYS; key++) {
                        gr_transport_reference(&w->tr, &w->sky, gr_v3(0.5f, 0.0f, -0.25f), df,
                                               REF_SPP, (uint64_t)(1000 * k + key), NULL, NULL,
                                               &r);
                        for (part = 0; part < N_PART; part++) {
                            for (c = 0; c < 3; c++) {
                                ref[part][c] += chan(part_of(&r, part), c) / (double)REF_KEYS;
                            }
                        }
                    }
                    for (c = 0; c < 3; c++) {
                        /* the parts this lighting lights */
                        int lit_parts[2], dark_parts[2], q = 0;
                        lit_parts[0] = (lit == 0) ? FLOOR_SKY : FLOOR_SUN;
                        lit_parts[1] = (lit == 0) ? SCAT_SKY : SCAT_SUN;
                        dark_parts[0] = (lit == 0) ? FLOOR_SUN : FLOOR_SKY;
                        dark_parts[1] = (lit == 0) ? SCAT_SUN : SCAT_SKY;
                        for (q = 0; q < 2; q++) {
                            int p = lit_parts[q];
                            R.ref[p][k][c] = ref[p][c];
                            R.fast[p][k][c] = chan(part_of(&f, p), c);
                            R.dark_ref = fmax(R.dark_ref, fabs(ref[dark_parts[q]][c]));
                            R.dark_fast =
                                fmax(R.dark_fast, fabs(chan(part_of(&f, dark_parts[q]), c)));
                        }
                        if (lit == 0) {
                            R.want[FLOOR_SKY][k][c] = cf_floor_sky(&o, d, c, 64);
                            R.want[SCAT_SKY][k][c] = cf_scat_sky(&o, d, c, 64, 128);
                        } else {
                            R.want[FLOOR_SUN][k][c] = cf_floor_sun(&o, d, c);
                            R.want[SCAT_SUN][k][c] = cf_scat_sun(&o, d, c);
                        }
                    }
                }
                world_free(w);
                free(w);
            }
        }
    }
    R.done = 1;
    print_table();
}

/* Every case of one part against the closed form within tol, after
 * printing the worst; which = 0 the reference, 1 the fast path. */
static void check_part(int part, int which, double tol)
{
    int k = 0, c = 0, worst_k = 0, worst_c = 0, n_bad = 0;
    double worst = 0;
    compute();
    for (k = 0; k < N_CASE; k++) {
        for (c = 0; c < 3; c++) {
            double got = which ? R.fast[part][k][c] : R.ref[part][k][c];
            double e = fabs(rel(got, R.want[part][k][c]));
            assert_true(R.want[part][k][c] > 0.0);
            if (!(e <= tol)) {
                n_bad++;
            }
            if (!(e <= worst)) {
                worst = e;
                worst_k = k;
                worst_c = c;
            }
        }
    }
    print_message("%s, %s: worst |rel| %.3g%% (D %.0f, g %.1f, view %.0f, %c); %d of %d "
                  "beyond %.3g%%\n",
                  part_name[part], which ? "fast" : "reference", 100.0 * worst,
                  depths[worst_k / (N_G * N_VIEW)], gs[(worst_k / N_VIEW) % N_G],
                  view_theta[worst_k % N_VIEW], "RGB"[worst_c], n_bad, 3 * N_CASE, 100.0 * tol);
    for (k = 0; k < N_CASE; k++) {
        for (c = 0; c < 3; c++) {
            double got = which ? R.fast[part][k][c] : R.ref[part][k][c];
            assert_true(fabs(rel(got, R.want[part][k][c])) <= tol);
        }
    }
}

/* ---- the oracle's own checks ---- */

static void test_oracle_quadrature(void **state)
{
    static double x[GL_MAX], w[GL_MAX];
    optics o;
    gr_scene s;
    int v = 0, c = 0, gi = 0, di = 0, i = 0;
    double m = 0;
    (void)state;
    /* the rule: exact for polynomials of degree 2n - 1 */
    gauss_legendre(64, 0.0, 1.0, x, w);
    for (i = 0; i < 64; i++) {
        m += w[i] * pow(x[i], 127.0);
    }
    assert_true(fabs(m - 1.0 / 128.0) <= 1e-14);
    gauss_legendre(7, -1.0, 2.0, x, w);
    m = 0;
    for (i = 0; i < 7; i++) {
        m += w[i] * pow(x[i], 13.0);
    }
    assert_true(fabs(m - (pow(2.0, 14.0) - 1.0) / 14.0) <= 1e-10);
    /* Fresnel at normal incidence, and reciprocity across the surface */
    assert_true(fabs(gr_test_fresnel(1.0, 1.0, 1.34) - pow(0.34 / 2.34, 2.0)) <= 1e-15);
    assert_true(fabs(gr_test_fresnel(0.6, 1.0, 1.34) - gr_test_fresnel(snell_cos(0.6, 1.34), 1.34, 1.0)) <= 1e-14);
    gr_scene_default(&s);
    for (di = 0; di < N_DEPTH; di++) {
        for (gi = 0; gi < N_G; gi++) {
            s.water.depth = (float)depths[di];
            s.water.g = (float)gs[gi];
            s.sky.color = gr_v3(0.5f, 0.6f, 0.8f);
            optics_of(&s, &o);
            for (v = 0; v < N_VIEW; v++) {
                double d[3];
                (void)view_dir(v, d);
                for (c = 0; c < 3; c++) {
                    /* doubling the nodes changes nothing at 1e-10 */
                    double f1 = cf_floor_sky(&o, d, c, 64), f2 = cf_floor_sky(&o, d, c, 128);
                    double s1 = cf_scat_sky(&o, d, c, 64, 128);
                    double s2 = cf_scat_sky(&o, d, c, 128, 256);
                    assert_true(fabs(f1 - f2) <= 1e-10 * f2);
                    assert_true(fabs(s1 - s2) <= 1e-10 * s2);
                    if (gi == 0) {
                        /* g = 0: rho = 1 / 4 pi, no azimuth left; the 2-D
                         * rule against the radial integral alone */
                        double r = 0, mu_v = 0, wv[3], xv = 0;
                        view_of(&o, d, &mu_v, wv, &xv);
                        gauss_legendre(64, 0.0, 0.5 * PI, x, w);
                        for (i = 0; i < 64; i++) {
                            double ca = cos(x[i]), mw = snell_cos(ca, o.n);
                            r += w[i] * trans(ca, o.n) * (ca / mw) * inner(&o, c, mu_v, mw) *
                                 sin(x[i]);
                        }
                        r *= xv * o.ss[c] * o.sky[c] * 2.0 * PI / (4.0 * PI);
                        assert_true(fabs(s1 - r) <= 1e-12 * r);
                    }
                }
            }
        }
    }
}

/* The parts a lighting leaves dark stay exactly dark, in both paths. */
static void test_dark_parts(void **state)
{
    (void)state;
    compute();
    print_message("largest dark part: reference %.3g, fast %.3g\n", R.dark_ref, R.dark_fast);
    assert_true(R.dark_ref == 0.0);
    assert_true(R.dark_fast == 0.0);
}

/* ---- the reference against the closed forms, 1 % ---- */

static void test_reference_floor_sky(void **state)
{
    (void)state;
    check_part(FLOOR_SKY, 0, 0.01);
}

static void test_reference_floor_sun(void **state)
{
    (void)state;
    check_part(FLOOR_SUN, 0, 0.01);
}

static void test_reference_scat_sun(void **state)
{
    (void)state;
    check_part(SCAT_SUN, 0, 0.01);
}

/* The g = 0.9 cases fail with a cyclic-shift pairing of the distance and
 * direction strata; the keyed permutation passes them. */
static void test_reference_scat_sky(void **state)
{
    (void)state;
    check_part(SCAT_SKY, 0, 0.01);
}

/* ---- the fast path: sun parts exact to rounding, sky parts 2 % ---- */

static void test_fast_floor_sun(void **state)
{
    (void)state;
    check_part(FLOOR_SUN, 1, 2e-4);
}

static void test_fast_scat_sun(void **state)
{
    (void)state;
    check_part(SCAT_SUN, 1, 2e-4);
}

/* The target; today biased low (SH truncation at the Snell
 * window's edge), another engineer's fix pending. */
static void test_fast_floor_sky(void **state)
{
    (void)state;
    check_part(FLOOR_SKY, 1, 0.02);
}

static void test_fast_scat_sky(void **state)
{
    (void)state;
    check_part(SCAT_SKY, 1, 0.02);
}

/* ---- the volume grid's depth levels at 20 m ---- */

#define N_LEVELS 4

/* Open water at 20 m under the constant sky with 8, 16, 32 and 64 depth
 * levels: the sky's scattering against the closed form at each (printed;
 * the 2 % target is test_fast_scat_sky's), and what the levels must not
 * change: the floor field is computed at the same points with the same
 * rays whatever the volume grid, so the floor's sky light is the same
 * bits; and the levels' trilinear interpolation in depth converges, so
 * the change from 32 to 64 levels is smaller than from 8 to 16. */
static void test_fast_volume_levels(void **state)
{
    static const int levels[N_LEVELS] = {8, 16, 32, 64};
    double got[N_G][N_VIEW][3][N_LEVELS], want[N_G][N_VIEW][3];
    gr_vec3 floor0[N_G][N_VIEW];
    int gi = 0, li = 0, v = 0, c = 0;
    (void)state;
    for (gi = 0; gi < N_G; gi++) {
        for (li = 0; li < N_LEVELS; li++) {
            world *w = (world *)malloc(sizeof *w);
            optics o;
            assert_non_null(w);
            world_init(w, 20.0, gs[gi], 1, levels[li]);
            optics_of(&w->s, &o);
            for (v = 0; v < N_VIEW; v++) {
                double d[3];
                gr_vec3 df = view_dir(v, d);
                gr_tr_parts f;
                gr_transport_pixel(&w->tr, gr_v3(0.5f, 0.0f, -0.25f), df, NULL, NULL, &f);
                for (c = 0; c < 3; c++) {
                    got[gi][v][c][li] = chan(f.scat_sky, c);
                    want[gi][v][c] = cf_scat_sky(&o, d, c, 64, 128);
                }
                if (li == 0) {
                    floor0[gi][v] = f.floor_sky;
                } else {
                    assert_memory_equal(&floor0[gi][v], &f.floor_sky, sizeof(gr_vec3));
                }
            }
            world_free(w);
            free(w);
        }
    }
    print_message("fast scat-sky at D 20 against the closed form, by volume levels "
                  "(rel = (fast - closed) / closed)\n");
    print_message("%3s %4s %2s %9s %9s %9s %9s\n", "g", "view", "ch", "8", "16", "32", "64");
    for (gi = 0; gi < N_G; gi++) {
        for (v = 0; v < N_VIEW; v++) {
            for (c = 0; c < 3; c++) {
                print_message("%3.1f %4.0f %2c %+8.3f%% %+8.3f%% %+8.3f%% %+8.3f%%\n", gs[gi],
                              view_theta[v], "RGB"[c], 100.0 * rel(got[gi][v][c][0], want[gi][v][c]),
                              100.0 * rel(got[gi][v][c][1], want[gi][v][c]),
                              100.0 * rel(got[gi][v][c][2], want[gi][v][c]),
                              100.0 * rel(got[gi][v][c][3], want[gi][v][c]));
            }
        }
    }
    /* The interpolation in depth converges: the change from 32 to 64
     * levels is smaller than from 8 to 16. Since the volume field is
     * stored with its mean attenuation taken out (docs/transport.md), both
     * changes are small, and where the 8-to-16 change is itself within the
     * precompute's own Monte Carlo noise (its 3072 jittered rays differ
     * from point to point: about 2e-4 relative here) there is nothing to
     * converge: then every level must stay within that noise, 5e-4, of the
     * 8 levels' value. Every level is within 2 % of the closed form. */
    for (gi = 0; gi < N_G; gi++) {
        for (v = 0; v < N_VIEW; v++) {
            for (c = 0; c < 3; c++) {
                double *q = got[gi][v][c], noise = 5e-4 * fabs(want[gi][v][c]);
                int l = 0;
                if (fabs(q[1] - q[0]) > noise) {
                    assert_true(fabs(q[3] - q[2]) < fabs(q[1] - q[0]));
                } else {
                    for (l = 1; l < 4; l++) {
                        assert_true(fabs(q[l] - q[0]) <= noise);
                    }
                }
                for (l = 0; l < 4; l++) {
                    assert_true(fabs(rel(q[l], want[gi][v][c])) <= 0.02);
                }
            }
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_oracle_quadrature),
        cmocka_unit_test(test_dark_parts),
        cmocka_unit_test(test_reference_floor_sky),
        cmocka_unit_test(test_reference_floor_sun),
        cmocka_unit_test(test_reference_scat_sun),
        cmocka_unit_test(test_reference_scat_sky),
        cmocka_unit_test(test_fast_floor_sun),
        cmocka_unit_test(test_fast_scat_sun),
        cmocka_unit_test(test_fast_floor_sky),
        cmocka_unit_test(test_fast_scat_sky),
        cmocka_unit_test(test_fast_volume_levels),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
