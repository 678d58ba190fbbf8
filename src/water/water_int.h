/*
 * water_int.h - the private side of water/: the wave state's layout and
 * the helpers shared between waves.c, gerstner.c and spectrum.c.
 */
#ifndef GROTTO_WATER_INT_H
#define GROTTO_WATER_INT_H

#include "grotto/water.h"

#ifndef GR_INTERNAL
#define GR_INTERNAL
#endif

/* One Gerstner component, resolved for evaluation. */
typedef struct gr__gwave {
    gr_real dx, dz;   /* unit direction of travel */
    gr_real k;        /* 1/m: 2 pi / wavelength */
    gr_real a;        /* m: amplitude */
    gr_real qa;       /* m: Q A after the steepness limit */
    double omega;     /* rad/s: sqrt(g k) */
    double phase0;    /* rad: the component's phase */
    gr_real phase_t;  /* rad, [0, 2 pi): phase0 - omega t, at the last update */
} gr__gwave;

/* The spectral patch. All arrays live in the caller's memory block. */
typedef struct gr__ocean {
    int n;               /* FFT points per side */
    gr_real size;        /* m: patch side */
    gr_real inv_texel;   /* n / size: texels per metre */
    gr_real choppy;      /* lambda */
    int has_chop;        /* choppy > 0: the displacement fields are made */
    gr_fft_plan plan;
    float *h0_re, *h0_im; /* n*n: h~0(k) at index r*n + c */
    double *omega;       /* (n/2+1)^2: rad/s, omega(|kx|, |kz|) at [|j|(n/2+1) + |i|] */
    float *cs_c, *cs_s;  /* (n/2+1)^2: cos, sin of -omega t at the update */
    float *inv_k;        /* (n/2+1)^2: 1/|k| in m, 0 at k = 0 */
    float *fields;       /* 8 planes of n*n floats, gr_waves_patch's order;
                            the 2-D FFTs run in place on pairs of planes */
} gr__ocean;

struct gr_waves {
    gr_wave_model model;
    /* the calm cave */
    gr_real calm, bx0, bz0, bx1, bz1, blend;
    /* gerstner */
    int n_waves;
    gr__gwave waves[GR_GERSTNER_MAX];
    gr_real steep_scale;
    /* spectrum */
    gr__ocean ocean;
};

/* Rounds up to a multiple of 16 bytes (every sub-array starts aligned). */
#define GR__ALIGN16(x) (((x) + (size_t)15) & ~(size_t)15)

/* phase0 - omega t reduced to [0, 2 pi) in double, then rounded: keeps the
 * float phase accurate for any t. */
GR_INTERNAL gr_real gr__phase(double phase0, double omega, double t);

/* The displacement (dx, h, dz) and its derivatives at rest (x, z) for the
 * Gerstner model (gerstner.c): d[0..2] displacement, jx = d/dx of it,
 * jz = d/dz of it. */
GR_INTERNAL void gr__gerstner_eval(const gr_waves *w, gr_real x, gr_real z, gr_real d[3],
                                   gr_real jx[3], gr_real jz[3]);

/* The same for the spectral patch (spectrum.c), bilinear. */
GR_INTERNAL void gr__ocean_eval(const gr__ocean *o, gr_real x, gr_real z, gr_real d[3],
                                gr_real jx[3], gr_real jz[3]);

/* Bytes of the ocean for resolution n; init into mem; update to t. */
GR_INTERNAL size_t gr__ocean_size(int n);
GR_INTERNAL gr_status gr__ocean_init(gr__ocean *o, const gr_waves_desc *desc, uint32_t seed,
                                     void *mem, size_t size, gr_error *err);
GR_INTERNAL void gr__ocean_update(gr__ocean *o, double t);

/* The directional spectrum S(kx, kz) (m^4: height variance per unit of
 * wavenumber area) that spectrum.c samples, in double (docs/water.md). */
GR_INTERNAL double gr__spectrum_density(const gr_waves_desc *desc, double kx, double kz);

#endif /* GROTTO_WATER_INT_H */
