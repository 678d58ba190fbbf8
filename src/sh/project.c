/*
 * project.c - direction sets with weights, projection of sampled
 * functions, of environment maps and of the sky, and reconstruction.
 *
 * Projection is the quadrature c_k = integral f y_k dw ~ sum_i w_i f(w_i)
 * y_k(w_i) (the y_k are orthonormal, docs/sh.md).
 * Gauss rule: Gauss-Legendre in cos(theta) times the trapezoid (equal
 * steps) in phi - exact for polynomials of degree <= 2n - 1 in cos(theta)
 * and trigonometric polynomials of degree <= n_phi - 1 in phi (Abramowitz
 * & Stegun 25.4.29; Atkinson, "Numerical integration on the sphere", 1982).
 * The nodes are the roots of P_n found by Newton's method from the
 * Tricomi-style guess cos(pi (k + 3/4) / (n + 1/2)), weights 2 / ((1 - x^2)
 * P_n'(x)^2) (Abramowitz & Stegun 25.4.29); each node is computed on its
 * own, so the sky projection needs no memory, and node i is exactly the
 * negative of node n-1-i.
 * Env maps: a texel is constant over [phi0, phi1) x [theta0, theta1); its
 * solid angle is exactly (phi1 - phi0)(cos theta0 - cos theta1), and a
 * Gauss rule in (cos theta, phi) with weights summing to that integrates
 * y_k over it.
 * Determinism: every sum runs in a fixed order (texels row by row,
 * directions in index order); the jitter is a hash of (seed, index).
 */
#include "grotto/sh.h"
#include "grotto/sky.h"

#define MAX_CH 16
#define MAX_N (GR_SH_MAX_BANDS * GR_SH_MAX_BANDS)

/* Node i (ascending in x) of the n-point Gauss-Legendre rule on [-1, 1],
 * and its weight. */
static void gl_node(int n, int i, double *x_out, double *w_out)
{
    int k = (i < n - 1 - i) ? i : (n - 1 - i); /* the mirror pair index */
    double x = gr_cos(GR_PI * ((double)k + 0.75) / ((double)n + 0.5));
    double dp = 0.0;
    int it = 0, j = 0;

    if ((2 * k) + 1 == n) {
        x = 0.0; /* the middle node of an odd rule is exactly 0 */
    }
    /* Newton on P_n; 100 steps is far more than the quadratic convergence
     * needs (< 10 for n <= 4096), the cap only guarantees termination. */
    for (it = 0; it < 100; it++) {
        double p0 = 1.0, p1 = x, dx = 0.0;
        for (j = 2; j <= n; j++) {
            double p2 = ((((double)(2 * j) - 1.0) * x * p1) - (((double)j - 1.0) * p0)) / (double)j;
            p0 = p1;
            p1 = p2;
        }
        dp = (double)n * ((x * p1) - p0) / ((x * x) - 1.0);
        if ((2 * k) + 1 == n) {
            break;
        }
        dx = p1 / dp;
        x -= dx;
        if (((dx < 0.0) ? -dx : dx) <= 1e-16) {
            break;
        }
    }
    /* P_n' at the final node for the weight. */
    {
        double p0 = 1.0, p1 = x;
        for (j = 2; j <= n; j++) {
            double p2 = ((((double)(2 * j) - 1.0) * x * p1) - (((double)j - 1.0) * p0)) / (double)j;
            p0 = p1;
            p1 = p2;
        }
        dp = (double)n * ((x * p1) - p0) / ((x * x) - 1.0);
    }
    *w_out = 2.0 / ((1.0 - (x * x)) * dp * dp);
    /* k indexes the nodes from the top (x > 0); ascending order wants the
     * negative twin for i < n/2. */
    *x_out = (i == k && (2 * k) + 1 != n) ? -x : x;
}

/* The world direction of SH-frame (cos theta, cos phi, sin phi). */
static void dir_from(double ct, double cp, double sp, double *d)
{
    double s2 = 1.0 - (ct * ct);
    double st = (s2 > 0.0) ? gr_sqrt(s2) : 0.0;
    d[0] = st * cp;  /* world x = SH x */
    d[1] = ct;       /* world y = SH z */
    d[2] = -st * sp; /* world z = -SH y */
}

size_t gr_sh_dirs_count(gr_sh_domain dom, int n_theta, int n_phi)
{
    if (n_theta < 1 || n_phi < 1 || n_theta > 65536 || n_phi > 65536) {
        return 0;
    }
    if (dom != GR_SH_SPHERE && dom != GR_SH_HEMISPHERE && dom != GR_SH_SPHERE_SPLIT) {
        return 0;
    }
    return (size_t)n_theta * (size_t)n_phi * ((dom == GR_SH_SPHERE_SPLIT) ? 2u : 1u);
}

static gr_status check_dirs_args(gr_sh_domain dom, int n_theta, int max_theta, int n_phi,
                                 const double *dirs, const double *w, gr_error *err)
{
    if (dirs == NULL || w == NULL) {
        return gr_error_set(err, GR_EINVAL, "direction set: NULL output");
    }
    if (dom != GR_SH_SPHERE && dom != GR_SH_HEMISPHERE && dom != GR_SH_SPHERE_SPLIT) {
        return gr_error_set(err, GR_EINVAL, "direction set: unknown domain %d", (int)dom);
    }
    if (n_theta < 1 || n_theta > max_theta) {
        return gr_error_set(err, GR_EINVAL, "direction set: n_theta must be 1..%d", max_theta);
    }
    if (n_phi < 1 || n_phi > 65536) {
        return gr_error_set(err, GR_EINVAL, "direction set: n_phi must be 1..65536");
    }
    return GR_OK;
}

gr_status gr_sh_dirs_gauss(gr_sh_domain dom, int n_theta, int n_phi, double *dirs, double *w,
                           gr_error *err)
{
    gr_status st = check_dirs_args(dom, n_theta, 4096, n_phi, dirs, w, err);
    int n_h = (dom == GR_SH_SPHERE_SPLIT) ? 2 : 1;
    int h = 0, i = 0, j = 0;
    size_t o = 0;

    if (st != GR_OK) {
        return st;
    }
    for (h = 0; h < n_h; h++) {
        for (i = 0; i < n_theta; i++) {
            double x = 0.0, wx = 0.0, ct = 0.0, wt = 0.0;
            gl_node(n_theta, i, &x, &wx);
            if (dom == GR_SH_SPHERE) {
                ct = x;
                wt = wx;
            } else {
                /* [-1, 1] -> [0, 1]: the upper hemisphere; the second
                 * half of a split rule is its mirror image. */
                ct = 0.5 * (x + 1.0);
                wt = 0.5 * wx;
                if (h == 1) {
                    ct = -ct;
                }
            }
            for (j = 0; j < n_phi; j++) {
                double phi = 2.0 * GR_PI * ((double)j + 0.5) / (double)n_phi;
                dir_from(ct, gr_cos(phi), gr_sin(phi), dirs + (3 * o));
                w[o] = wt * (2.0 * GR_PI / (double)n_phi);
                o++;
            }
        }
    }
    gr_error_clear(err);
    return GR_OK;
}

/* A double in [0, 1) from the top 53 bits of a hash. */
static double unit53(uint64_t h) { return (double)(h >> 11) * (1.0 / 9007199254740992.0); }

gr_status gr_sh_dirs_stratified(gr_sh_domain dom, int n_theta, int n_phi, uint64_t seed,
                                double *dirs, double *w, gr_error *err)
{
    gr_status st = check_dirs_args(dom, n_theta, 65536, n_phi, dirs, w, err);
    size_t n = 0, o = 0;
    int n_h = (dom == GR_SH_SPHERE_SPLIT) ? 2 : 1;
    int h = 0, i = 0, j = 0;
    double wi = 0.0;

    if (st != GR_OK) {
        return st;
    }
    n = gr_sh_dirs_count(dom, n_theta, n_phi);
    wi = ((dom == GR_SH_HEMISPHERE) ? 2.0 : 4.0) * GR_PI / (double)n;
    for (h = 0; h < n_h; h++) {
        for (i = 0; i < n_theta; i++) {
            for (j = 0; j < n_phi; j++) {
                /* Two hashes per cell, keyed by (seed, cell index). */
                uint64_t h1 = gr_hash64(seed ^ gr_hash64((uint64_t)o + 0x9e3779b97f4a7c15ULL));
                uint64_t h2 = gr_hash64(h1 ^ 0xd1b54a32d192ed03ULL);
                double u = ((double)i + unit53(h1)) / (double)n_theta;
                double v = ((double)j + unit53(h2)) / (double)n_phi;
                double ct = 0.0, phi = 2.0 * GR_PI * v;
                if (dom == GR_SH_SPHERE) {
                    ct = 1.0 - (2.0 * u);
                } else {
                    ct = (h == 0) ? (1.0 - u) : -(1.0 - u);
                }
                dir_from(ct, gr_cos(phi), gr_sin(phi), dirs + (3 * o));
                w[o] = wi;
                o++;
            }
        }
    }
    gr_error_clear(err);
    return GR_OK;
}

/* out[c*nk + k] += wv[c] * y[k]. */
static void accumulate(int nk, int n_ch, const double *y, const double *wv, double *out)
{
    int c = 0, k = 0;
    for (c = 0; c < n_ch; c++) {
        for (k = 0; k < nk; k++) {
            out[(c * nk) + k] += wv[c] * y[k];
        }
    }
}

static gr_status check_project_args(int L, int n_ch, double *out, gr_error *err)
{
    if (L < 1 || L > GR_SH_MAX_BANDS) {
        return gr_error_set(err, GR_EINVAL, "bands L must be 1..%d", GR_SH_MAX_BANDS);
    }
    if (n_ch < 1 || n_ch > MAX_CH) {
        return gr_error_set(err, GR_EINVAL, "channels must be 1..%d", MAX_CH);
    }
    if (out == NULL) {
        return gr_error_set(err, GR_EINVAL, "projection: NULL output");
    }
    return GR_OK;
}

static void zero(double *out, int n)
{
    int i = 0;
    for (i = 0; i < n; i++) {
        out[i] = 0.0;
    }
}

gr_status gr_sh_project_samples_d(int L, size_t n, const double *dirs, const double *w,
                                  const double *values, int n_ch, double *out, gr_error *err)
{
    gr_status st = check_project_args(L, n_ch, out, err);
    double y[MAX_N], wv[MAX_CH];
    size_t i = 0;
    int c = 0;

    if (st != GR_OK) {
        return st;
    }
    if (n > 0 && (dirs == NULL || w == NULL || values == NULL)) {
        return gr_error_set(err, GR_EINVAL, "projection: NULL samples");
    }
    zero(out, n_ch * L * L);
    for (i = 0; i < n; i++) {
        gr_sh_eval_d(L, dirs[3 * i], dirs[(3 * i) + 1], dirs[(3 * i) + 2], y);
        for (c = 0; c < n_ch; c++) {
            wv[c] = w[i] * values[(i * (size_t)n_ch) + (size_t)c];
        }
        accumulate(L * L, n_ch, y, wv, out);
    }
    gr_error_clear(err);
    return GR_OK;
}

gr_status gr_sh_project_fn_d(int L, size_t n, const double *dirs, const double *w, gr_sh_fn_d fn,
                             void *ud, int n_ch, double *out, gr_error *err)
{
    gr_status st = check_project_args(L, n_ch, out, err);
    double y[MAX_N], v[MAX_CH], wv[MAX_CH];
    size_t i = 0;
    int c = 0;

    if (st != GR_OK) {
        return st;
    }
    if (fn == NULL || (n > 0 && (dirs == NULL || w == NULL))) {
        return gr_error_set(err, GR_EINVAL, "projection: NULL function or samples");
    }
    zero(out, n_ch * L * L);
    for (i = 0; i < n; i++) {
        for (c = 0; c < n_ch; c++) {
            v[c] = 0.0;
        }
        fn(ud, dirs + (3 * i), v);
        gr_sh_eval_d(L, dirs[3 * i], dirs[(3 * i) + 1], dirs[(3 * i) + 2], y);
        for (c = 0; c < n_ch; c++) {
            wv[c] = w[i] * v[c];
        }
        accumulate(L * L, n_ch, y, wv, out);
    }
    gr_error_clear(err);
    return GR_OK;
}

gr_status gr_sh_project_envmap(const struct gr_envmap *map, int L, int sub, double scale,
                               double *out, gr_error *err)
{
    gr_status st = check_project_args(L, 3, out, err);
    double gx[8], gw[8], y[MAX_N], wv[3];
    int r = 0, c = 0, a = 0, b = 0, ch = 0;
    double dphi = 0.0;

    if (st != GR_OK) {
        return st;
    }
    if (map == NULL || map->rgb == NULL || map->width < 1 || map->height < 1) {
        return gr_error_set(err, GR_EINVAL, "env map projection: no map, or an empty one");
    }
    if (sub < 1 || sub > 8) {
        return gr_error_set(err, GR_EINVAL, "env map projection: sub must be 1..8");
    }
    if (!gr_isfinite(scale)) {
        return gr_error_set(err, GR_EINVAL, "env map projection: scale must be finite");
    }
    for (a = 0; a < sub; a++) {
        gl_node(sub, a, &gx[a], &gw[a]);
    }
    zero(out, 3 * L * L);
    dphi = 2.0 * GR_PI / (double)map->width;
    for (r = 0; r < map->height; r++) {
        /* Row r spans theta in [pi r / H, pi (r + 1) / H] (row 0 at the
         * zenith); its cos(theta) interval is [c1, c0]. */
        double c0 = gr_cos(GR_PI * (double)r / (double)map->height);
        double c1 = gr_cos(GR_PI * (double)(r + 1) / (double)map->height);
        if (r == 0) {
            c0 = 1.0;
        }
        if (r + 1 == map->height) {
            c1 = -1.0;
        }
        for (a = 0; a < sub; a++) {
            double ct = (0.5 * (c0 + c1)) + (0.5 * (c0 - c1) * gx[a]);
            double wt = 0.5 * (c0 - c1) * gw[a];
            double s2 = 1.0 - (ct * ct);
            double st_ = (s2 > 0.0) ? gr_sqrt(s2) : 0.0;
            for (c = 0; c < map->width; c++) {
                const float *px = map->rgb + (3 * (((size_t)r * (size_t)map->width) + (size_t)c));
                for (b = 0; b < sub; b++) {
                    /* u in [c, c+1)/W; the map's azimuth p = 2 pi u - pi
                     * = atan2(d.x, -d.z) (grotto/sky.h). */
                    double u = ((double)c + (0.5 * (gx[b] + 1.0))) / (double)map->width;
                    double p = (2.0 * GR_PI * u) - GR_PI;
                    double wgt = wt * 0.5 * dphi * gw[b] * scale;
                    double dx = st_ * gr_sin(p), dz = -st_ * gr_cos(p);
                    gr_sh_eval_d(L, dx, ct, dz, y);
                    for (ch = 0; ch < 3; ch++) {
                        wv[ch] = wgt * (double)px[ch];
                    }
                    accumulate(L * L, 3, y, wv, out);
                }
            }
        }
    }
    gr_error_clear(err);
    return GR_OK;
}

gr_sh_sky_config gr_sh_sky_config_default(void)
{
    gr_sh_sky_config c;
    c.n_theta = 256;
    c.n_phi = 512;
    c.envmap_sub = 2;
    return c;
}

gr_status gr_sh_project_sky(const struct gr_sky *sky, int L, const gr_sh_sky_config *cfg,
                            double *out, gr_error *err)
{
    gr_sh_sky_config cf = (cfg != NULL) ? *cfg : gr_sh_sky_config_default();
    gr_status st = check_project_args(L, 3, out, err);
    double y[MAX_N], wv[3];
    int h = 0, i = 0, j = 0;

    if (st != GR_OK) {
        return st;
    }
    if (sky == NULL) {
        return gr_error_set(err, GR_EINVAL, "sky projection: NULL sky");
    }
    if (cf.n_theta < 1 || cf.n_theta > 4096 || cf.n_phi < 1 || cf.n_phi > 65536 ||
        cf.envmap_sub < 1 || cf.envmap_sub > 8) {
        return gr_error_set(err, GR_EINVAL,
                            "sky projection: config out of range (n_theta 1..4096, n_phi "
                            "1..65536, envmap_sub 1..8)");
    }
    if (sky->kind == GR_SKY_ENVMAP) {
        if (sky->envmap == NULL) {
            return gr_error_set(err, GR_EINVAL, "sky projection: env map sky without its map");
        }
        return gr_sh_project_envmap(sky->envmap, L, cf.envmap_sub, (double)sky->intensity, out,
                                    err);
    }
    zero(out, 3 * L * L);
    /* The GR_SH_SPHERE_SPLIT Gauss rule, node by node (gr_sh_dirs_gauss). */
    for (h = 0; h < 2; h++) {
        for (i = 0; i < cf.n_theta; i++) {
            double x = 0.0, wx = 0.0, ct = 0.0, wt = 0.0;
            gl_node(cf.n_theta, i, &x, &wx);
            ct = 0.5 * (x + 1.0);
            wt = 0.5 * wx * (2.0 * GR_PI / (double)cf.n_phi);
            if (h == 1) {
                ct = -ct;
            }
            for (j = 0; j < cf.n_phi; j++) {
                double phi = 2.0 * GR_PI * ((double)j + 0.5) / (double)cf.n_phi;
                double d[3];
                gr_vec3 rad;
                dir_from(ct, gr_cos(phi), gr_sin(phi), d);
                rad = gr_sky_radiance(sky, gr_v3((gr_real)d[0], (gr_real)d[1], (gr_real)d[2]));
                gr_sh_eval_d(L, d[0], d[1], d[2], y);
                wv[0] = wt * (double)rad.x;
                wv[1] = wt * (double)rad.y;
                wv[2] = wt * (double)rad.z;
                accumulate(L * L, 3, y, wv, out);
            }
        }
    }
    gr_error_clear(err);
    return GR_OK;
}

double gr_sh_reconstruct_d(int L, const double *c, double x, double y, double z)
{
    double b[MAX_N], s = 0.0;
    int k = 0;
    if (L < 1 || L > GR_SH_MAX_BANDS || c == NULL) {
        return 0.0;
    }
    gr_sh_eval_d(L, x, y, z, b);
    for (k = 0; k < L * L; k++) {
        s += c[k] * b[k];
    }
    return s;
}

gr_real gr_sh_reconstruct_f(int L, const gr_real *c, gr_vec3 d)
{
    gr_real b[MAX_N], s = GR_R(0.0);
    int k = 0;
    if (L < 1 || L > GR_SH_MAX_BANDS || c == NULL) {
        return GR_R(0.0);
    }
    gr_sh_eval_f(L, d, b);
    for (k = 0; k < L * L; k++) {
        s += c[k] * b[k];
    }
    return s;
}
