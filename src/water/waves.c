/*
 * waves.c - the wave state: building it from a gr_waves_desc into caller
 * memory, moving it in time, sampling the displaced surface, and the
 * calm-cave attenuation shared by every model.
 *
 * Algorithm: the surface is a displacement field D(x0, t) = (Dx, h, Dz)
 * over rest points x0 = (x, 0, z) (Gerstner: gerstner.c; the spectral
 * ocean: spectrum.c), scaled by the calm factor f(x0):
 *   P(x0) = x0 + f(x0) D(x0).
 * Its normal is dP/dz x dP/dx with dP/dx = e_x + f dD/dx + (df/dx) D (and
 * the same in z), so the gradient of f is part of the exact normal and the
 * calm transition leaves no kink in the shading.
 *
 * The calm cave: f = calm inside the box, and across a band of width
 * calm_blend outside it f rises to 1 with the smoothstep
 * s(u) = u^2 (3 - 2u) of u = (Euclidean distance to the box) / calm_blend.
 * C1: no seam in position or normal.
 *
 * Invariants: the state is built in one caller block, the gr_waves first;
 * nothing points outside the block. The Gerstner steepness is limited here
 * (gr_waves_init), once, so every sample obeys it.
 *
 * Determinism: init and update are pure functions of (desc, seed, t); the
 * per-component phases are reduced in double so a late t loses no
 * accuracy; sampling is a fixed sequence of float operations.
 */
#include "water_int.h"

#define DEG2RAD_D (GR_PI / 180.0)

static int is_pow2(int n) { return n >= 1 && (n & (n - 1)) == 0; }

gr_real gr__phase(double phase0, double omega, double t)
{
    const double two_pi = 2.0 * GR_PI;
    double p = phase0 - (omega * t);
    float r = 0.0f;
    p -= two_pi * gr_floor(p / two_pi);
    r = (float)p;
    /* p just below 2 pi can round up to it: keep [0, 2 pi). */
    if (!(r < 2.0f * GR_PIF) || !(r >= 0.0f)) {
        r = 0.0f;
    }
    return r;
}

size_t gr_waves_size_bytes(const gr_waves_desc *desc)
{
    size_t s = GR__ALIGN16(sizeof(gr_waves));
    if (desc == NULL) {
        return 0;
    }
    if (desc->model == GR_WAVES_SPECTRUM) {
        if (!is_pow2(desc->resolution) || desc->resolution < 4 || desc->resolution > 1024) {
            return 0;
        }
        s += gr__ocean_size(desc->resolution);
    } else if (desc->model != GR_WAVES_FLAT && desc->model != GR_WAVES_GERSTNER) {
        return 0;
    }
    return s;
}

static int in_range(gr_real v, gr_real lo, gr_real hi) { return v >= lo && v <= hi; }

static gr_status check_desc(const gr_waves_desc *d, gr_error *err)
{
    int i = 0;
    if (d->model != GR_WAVES_FLAT && d->model != GR_WAVES_GERSTNER &&
        d->model != GR_WAVES_SPECTRUM) {
        return gr_error_set(err, GR_EINVAL, "waves.model: unknown model %d", (int)d->model);
    }
    if (d->grid < 2 || d->grid > 4096) {
        return gr_error_set(err, GR_EINVAL, "waves.grid = %d: out of range [2, 4096]", d->grid);
    }
    if (!in_range(d->calm, 0.0f, 1.0f)) {
        return gr_error_set(err, GR_EINVAL, "waves.calm: out of range [0, 1]");
    }
    if (!in_range(d->calm_blend, 0.0f, 1000.0f)) {
        return gr_error_set(err, GR_EINVAL, "waves.calm_blend: out of range [0, 1000]");
    }
    if (!(d->calm_box[0] <= d->calm_box[2]) || !(d->calm_box[1] <= d->calm_box[3]) ||
        !in_range(d->calm_box[0], -1e6f, 1e6f) || !in_range(d->calm_box[1], -1e6f, 1e6f) ||
        !in_range(d->calm_box[2], -1e6f, 1e6f) || !in_range(d->calm_box[3], -1e6f, 1e6f)) {
        return gr_error_set(err, GR_EINVAL,
                            "waves.calm_box: needs xmin <= xmax and zmin <= zmax within 1e6 m");
    }
    if (d->model == GR_WAVES_GERSTNER) {
        if (d->n_gerstner < 0 || d->n_gerstner > GR_GERSTNER_MAX) {
            return gr_error_set(err, GR_EINVAL, "waves.gerstner: %d components (at most %d)",
                                d->n_gerstner, GR_GERSTNER_MAX);
        }
        for (i = 0; i < d->n_gerstner; i++) {
            const gr_gerstner_wave *g = &d->gerstner[i];
            if (!(g->wavelength > 0.0f && g->wavelength <= 10000.0f) ||
                !in_range(g->amplitude, 0.0f, 100.0f) || !in_range(g->steepness, 0.0f, 1.0f) ||
                !in_range(g->direction, -360.0f, 360.0f) || !in_range(g->phase, -360.0f, 360.0f)) {
                return gr_error_set(err, GR_EINVAL,
                                    "waves.gerstner: component %d outside its ranges "
                                    "(docs/scene.md)",
                                    i + 1);
            }
        }
    }
    if (d->model == GR_WAVES_SPECTRUM) {
        if (!is_pow2(d->resolution) || d->resolution < 4 || d->resolution > 1024) {
            return gr_error_set(err, GR_EINVAL,
                                "waves.resolution = %d: not a power of two in [4, 1024]",
                                d->resolution);
        }
        if (!(d->wind_speed > 0.0f && d->wind_speed <= 50.0f)) {
            return gr_error_set(err, GR_EINVAL, "waves.wind_speed: out of range (0, 50]");
        }
        if (!(d->patch > 0.0f && d->patch <= 100000.0f)) {
            return gr_error_set(err, GR_EINVAL, "waves.patch: out of range (0, 100000]");
        }
        if (!in_range(d->fetch, 1.0f, 1e7f)) {
            return gr_error_set(err, GR_EINVAL, "waves.fetch: out of range [1, 1e7]");
        }
        if (!in_range(d->choppy, 0.0f, 4.0f)) {
            return gr_error_set(err, GR_EINVAL, "waves.choppy: out of range [0, 4]");
        }
        if (!in_range(d->wind_direction, -360.0f, 360.0f)) {
            return gr_error_set(err, GR_EINVAL, "waves.wind_direction: out of range [-360, 360]");
        }
        if (d->spectrum != GR_SPECTRUM_PHILLIPS && d->spectrum != GR_SPECTRUM_JONSWAP) {
            return gr_error_set(err, GR_EINVAL, "waves.spectrum: unknown spectrum %d",
                                (int)d->spectrum);
        }
    }
    return GR_OK;
}

gr_status gr_waves_init(const gr_waves_desc *desc, uint32_t seed, void *mem, size_t size,
                        gr_waves **out, gr_error *err)
{
    gr_waves *w = NULL;
    size_t need = 0, head = GR__ALIGN16(sizeof(gr_waves));
    gr_status st = GR_OK;
    int i = 0;
    if (out != NULL) {
        *out = NULL;
    }
    if (desc == NULL || mem == NULL || out == NULL) {
        return gr_error_set(err, GR_EINVAL, "gr_waves_init: no description, memory or output");
    }
    if (((uintptr_t)mem % 16u) != 0) {
        return gr_error_set(err, GR_EINVAL, "gr_waves_init: memory not aligned to 16 bytes");
    }
    st = check_desc(desc, err);
    if (st != GR_OK) {
        return st;
    }
    need = gr_waves_size_bytes(desc);
    if (size < need) {
        return gr_error_set(err, GR_ERANGE, "gr_waves_init: %zu bytes given, %zu needed", size,
                            need);
    }
    w = (gr_waves *)mem;
    {
        unsigned char *p = (unsigned char *)mem;
        size_t j = 0;
        for (j = 0; j < head; j++) {
            p[j] = 0;
        }
    }
    w->model = desc->model;
    w->calm = desc->calm;
    w->bx0 = desc->calm_box[0];
    w->bz0 = desc->calm_box[1];
    w->bx1 = desc->calm_box[2];
    w->bz1 = desc->calm_box[3];
    w->blend = desc->calm_blend;
    w->steep_scale = 1.0f;
    if (desc->model == GR_WAVES_GERSTNER) {
        double sum = 0.0, scale = 1.0;
        w->n_waves = desc->n_gerstner;
        for (i = 0; i < desc->n_gerstner; i++) {
            const gr_gerstner_wave *g = &desc->gerstner[i];
            double k = (2.0 * GR_PI) / (double)g->wavelength;
            sum += (double)g->steepness * k * (double)g->amplitude;
        }
        /* The no-loop rule: sum Q k A < 1; scale every Q alike down to the
         * documented limit rather than fail a scene a user tuned by eye. */
        if (sum > (double)GR_WAVES_STEEP_MAX) {
            scale = (double)GR_WAVES_STEEP_MAX / sum;
            w->steep_scale = (gr_real)scale;
        }
        for (i = 0; i < desc->n_gerstner; i++) {
            const gr_gerstner_wave *g = &desc->gerstner[i];
            gr__gwave *v = &w->waves[i];
            double a = (double)g->direction * DEG2RAD_D;
            double k = (2.0 * GR_PI) / (double)g->wavelength;
            v->dx = (gr_real)gr_sin(a);
            v->dz = (gr_real)(-gr_cos(a));
            v->k = (gr_real)k;
            v->a = g->amplitude;
            v->qa = (gr_real)((double)g->steepness * scale * (double)g->amplitude);
            v->omega = gr_sqrt((double)GR_WAVES_G * k);
            v->phase0 = (double)g->phase * DEG2RAD_D;
            v->phase_t = gr__phase(v->phase0, v->omega, 0.0);
        }
    } else if (desc->model == GR_WAVES_SPECTRUM) {
        st = gr__ocean_init(&w->ocean, desc, seed, (unsigned char *)mem + head, size - head, err);
        if (st != GR_OK) {
            return st;
        }
        gr__ocean_update(&w->ocean, 0.0);
    }
    *out = w;
    gr_error_clear(err);
    return GR_OK;
}

void gr_waves_update(gr_waves *w, double t)
{
    int i = 0;
    if (w == NULL) {
        return;
    }
    if (!gr_isfinite(t)) {
        t = 0.0;
    }
    if (w->model == GR_WAVES_GERSTNER) {
        for (i = 0; i < w->n_waves; i++) {
            w->waves[i].phase_t = gr__phase(w->waves[i].phase0, w->waves[i].omega, t);
        }
    } else if (w->model == GR_WAVES_SPECTRUM) {
        gr__ocean_update(&w->ocean, t);
    }
}

/* The calm factor and its gradient (dfx, dfz) at (x, z). */
static gr_real calm_eval(const gr_waves *w, gr_real x, gr_real z, gr_real *dfx, gr_real *dfz)
{
    gr_real ox = 0.0f, oz = 0.0f, d2 = 0.0f, d = 0.0f, u = 0.0f, s = 0.0f, ds = 0.0f;
    *dfx = 0.0f;
    *dfz = 0.0f;
    if (w->calm >= 1.0f) {
        return 1.0f;
    }
    if (x < w->bx0) {
        ox = x - w->bx0;
    } else if (x > w->bx1) {
        ox = x - w->bx1;
    }
    if (z < w->bz0) {
        oz = z - w->bz0;
    } else if (z > w->bz1) {
        oz = z - w->bz1;
    }
    d2 = (ox * ox) + (oz * oz);
    if (!(d2 > 0.0f)) {
        return w->calm;
    }
    if (!(w->blend > 0.0f)) {
        return 1.0f;
    }
    d = gr_sqrtf(d2);
    u = d / w->blend;
    if (u >= 1.0f) {
        return 1.0f;
    }
    s = (u * u) * (3.0f - (2.0f * u));
    /* ds/dd = 6 u (1 - u) / blend; grad d = (ox, oz) / d */
    ds = ((6.0f * u) * (1.0f - u)) / w->blend;
    *dfx = ((1.0f - w->calm) * ds) * (ox / d);
    *dfz = ((1.0f - w->calm) * ds) * (oz / d);
    return w->calm + ((1.0f - w->calm) * s);
}

gr_real gr_waves_calm_factor(const gr_waves *w, gr_real x, gr_real z)
{
    gr_real a = 0.0f, b = 0.0f;
    if (w == NULL) {
        return 1.0f;
    }
    return calm_eval(w, x, z, &a, &b);
}

void gr_waves_sample(const gr_waves *w, gr_real x, gr_real z, gr_vec3 *pos, gr_vec3 *nrm)
{
    gr_real d[3] = {0.0f, 0.0f, 0.0f}, jx[3] = {0.0f, 0.0f, 0.0f}, jz[3] = {0.0f, 0.0f, 0.0f};
    gr_real f = 1.0f, fx = 0.0f, fz = 0.0f;
    gr_vec3 tx, tz;
    if (w == NULL || w->model == GR_WAVES_FLAT) {
        if (pos != NULL) {
            *pos = gr_v3(x, 0.0f, z);
        }
        if (nrm != NULL) {
            *nrm = gr_v3(0.0f, 1.0f, 0.0f);
        }
        return;
    }
    if (w->model == GR_WAVES_GERSTNER) {
        gr__gerstner_eval(w, x, z, d, jx, jz);
    } else {
        gr__ocean_eval(&w->ocean, x, z, d, jx, jz);
    }
    f = calm_eval(w, x, z, &fx, &fz);
    if (pos != NULL) {
        *pos = gr_v3(x + (f * d[0]), f * d[1], z + (f * d[2]));
    }
    if (nrm != NULL) {
        /* dP/dx = e_x + f dD/dx + (df/dx) D, likewise in z */
        tx = gr_v3(1.0f + ((f * jx[0]) + (fx * d[0])), (f * jx[1]) + (fx * d[1]),
                   (f * jx[2]) + (fx * d[2]));
        tz = gr_v3((f * jz[0]) + (fz * d[0]), (f * jz[1]) + (fz * d[1]),
                   1.0f + ((f * jz[2]) + (fz * d[2])));
        *nrm = gr_v3_normalize(gr_v3_cross(tz, tx));
    }
}

gr_real gr_waves_steepness_scale(const gr_waves *w) { return (w == NULL) ? 1.0f : w->steep_scale; }

gr_wave_model gr_waves_model(const gr_waves *w) { return (w == NULL) ? GR_WAVES_FLAT : w->model; }

const float *gr_waves_patch(const gr_waves *w, int *n, gr_real *patch)
{
    if (w == NULL || w->model != GR_WAVES_SPECTRUM) {
        if (n != NULL) {
            *n = 0;
        }
        if (patch != NULL) {
            *patch = 0.0f;
        }
        return NULL;
    }
    if (n != NULL) {
        *n = w->ocean.n;
    }
    if (patch != NULL) {
        *patch = w->ocean.size;
    }
    return w->ocean.fields;
}
