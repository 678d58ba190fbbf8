/*
 * sh_ringing.c - the window table of docs/sh.md: what each window costs.
 *
 * A sharp visibility edge - the cap t >= cos(alpha) about world up (the
 * hemisphere, alpha = 90 deg, and a cave-mouth cone, alpha = 30 deg) - is
 * projected exactly (gr_sh_zonal_cap) on L = 3..6 bands, windowed (none,
 * Hanning, Lanczos), and measured:
 *   min    gr_sh_min_value at res 256 (131074 grid points + refinement)
 *   max    the largest value (overshoot above 1), the same search on -f
 *   L2     ||f - f_hat|| / ||f|| over the sphere; the functions are zonal,
 *          so this is 2 pi times a 1-D integral, done by 64-point
 *          Gauss-Legendre on each side of the edge (exact for these
 *          polynomials up to rounding).
 * Build and run from the repository root, after `make`:
 *     cc -std=c99 -O2 -Iinclude tools/sh_ringing.c build/libgrotto.a -lm -o build/sh_ringing
 *     ./build/sh_ringing
 * Deterministic: prints the same table every run.
 */
#include <math.h>
#include <stdio.h>

#include "grotto/sh.h"

#define PI 3.14159265358979323846

static void gauss_legendre(int n, double *x, double *w)
{
    int i, j, it;
    for (i = 0; i < n; i++) {
        double z = cos(PI * (i + 0.75) / (n + 0.5)), dp = 0.0, p0, p1;
        for (it = 0; it < 100; it++) {
            double dz;
            p0 = 1.0;
            p1 = z;
            for (j = 2; j <= n; j++) {
                double p2 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p0) / j;
                p0 = p1;
                p1 = p2;
            }
            dp = n * (z * p1 - p0) / (z * z - 1.0);
            dz = p1 / dp;
            z -= dz;
            if (fabs(dz) < 1e-16) {
                break;
            }
        }
        p0 = 1.0;
        p1 = z;
        for (j = 2; j <= n; j++) {
            double p2 = ((2.0 * j - 1.0) * z * p1 - (j - 1.0) * p0) / j;
            p0 = p1;
            p1 = p2;
        }
        dp = n * (z * p1 - p0) / (z * z - 1.0);
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
}

/* f_hat(t) for the zonal coefficients z (m = 0 only): sum_l z_l K_l P_l(t). */
static double zonal_value(int L, const double *z, double t)
{
    double p0 = 1.0, p1 = t, s = z[0] * sqrt(1.0 / (4.0 * PI));
    int l;
    if (L > 1) {
        s += z[1] * sqrt(3.0 / (4.0 * PI)) * t;
    }
    for (l = 2; l < L; l++) {
        double p2 = ((2.0 * l - 1.0) * t * p1 - (l - 1.0) * p0) / l;
        p0 = p1;
        p1 = p2;
        s += z[l] * sqrt((2.0 * l + 1.0) / (4.0 * PI)) * p1;
    }
    return s;
}

int main(void)
{
    static const char *names[] = { "none", "Hanning", "Lanczos" };
    static const double alphas[] = { 90.0, 30.0 };
    double gx[64], gw[64];
    int a, L, kind, i;

    gauss_legendre(64, gx, gw);
    printf("| edge | L | window | min | max | rel. L2 error |\n");
    printf("|---|---|---|---|---|---|\n");
    for (a = 0; a < 2; a++) {
        double c = cos(alphas[a] * PI / 180.0);
        if (alphas[a] == 90.0) {
            c = 0.0;
        }
        for (L = 3; L <= 6; L++) {
            for (kind = 0; kind < 3; kind++) {
                double z[GR_SH_MAX_BANDS], w[GR_SH_MAX_BANDS], f[GR_SH_MAX_BANDS * GR_SH_MAX_BANDS];
                double neg[GR_SH_MAX_BANDS * GR_SH_MAX_BANDS], mn, mx, e2 = 0.0;
                int l, k;
                gr_sh_zonal_cap(L, c, z);
                gr_sh_window_factors((gr_sh_window)kind, L, w);
                for (l = 0; l < L; l++) {
                    z[l] *= w[l];
                }
                for (k = 0; k < L * L; k++) {
                    f[k] = 0.0;
                }
                for (l = 0; l < L; l++) {
                    f[l * (l + 1)] = z[l];
                }
                for (k = 0; k < L * L; k++) {
                    neg[k] = -f[k];
                }
                mn = gr_sh_min_value(L, f, 256, NULL);
                mx = -gr_sh_min_value(L, neg, 256, NULL);
                /* [-1, c]: f = 0; [c, 1]: f = 1 */
                for (i = 0; i < 64; i++) {
                    double t0 = 0.5 * (c - 1.0) + 0.5 * (c + 1.0) * gx[i];
                    double t1 = 0.5 * (1.0 + c) + 0.5 * (1.0 - c) * gx[i];
                    double d0 = zonal_value(L, z, t0), d1 = zonal_value(L, z, t1) - 1.0;
                    e2 += 0.5 * (c + 1.0) * gw[i] * d0 * d0 + 0.5 * (1.0 - c) * gw[i] * d1 * d1;
                }
                /* ||f||^2 = 2 pi (1 - c); the 2 pi cancels */
                printf("| %s %.0f deg | %d | %s | %.4f | %.4f | %.4f |\n",
                       (a == 0) ? "hemisphere" : "cone", alphas[a], L, names[kind], mn, mx,
                       sqrt(e2 / (1.0 - c)));
            }
        }
    }
    return 0;
}
