/*
 * grotto/fixed.h - the per-frame path in integer arithmetic (docs/fixed.md).
 *
 * For targets without an FPU: a renderer that has been set up and prepared
 * in floating point (gr_renderer_prepare: on a host, or once on the board)
 * is converted, once, into integers (gr_fx_init: the only function here
 * that uses float); every frame after that (camera rays, the cave's own
 * BVH, shading, Fresnel, the fields' interpolation and SH dot products,
 * the scattering table, the march, tone mapping) is integer arithmetic
 * only: `make fx-nofloat` builds src/fixed/ for Cortex-M0+ and checks
 * that no floating-point instruction or soft-float helper is in it.
 *
 * Formats (docs/fixed.md gives ranges and errors): positions, lengths and
 * unit vectors Q16.16 (int32); attenuations and Fresnel Q2.30; radiance
 * unsigned 32-bit in units of 2^-rs, rs chosen per scene so its brightest
 * light fits (the sun's disc saturates); each field array a block of
 * 24-bit mantissas with one exponent.
 *
 * What it renders: the fast path (render.method = fast, single
 * scattering, the scattering table), a flat sea or Gerstner waves (the
 * wavy normal at the mean surface, as the float build's --primary
 * raycast),
 * any sky (tabulated), the sun traced, from the sun map or the sun grid,
 * any render.samples; gr_fx_init refuses the rest with the reason.
 */
#ifndef GROTTO_FIXED_H
#define GROTTO_FIXED_H

#include "grotto/render.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The cave's triangles and its binary BVH, in Q16.16 (fixed/bvh.c). */
typedef struct gr_fx_tri {
    int32_t v0[3], e1[3], e2[3]; /* a vertex and the two edges from it */
    uint32_t prim;               /* the mesh's triangle index */
} gr_fx_tri;

typedef struct gr_fx_node {
    int32_t lo[3], hi[3]; /* bounds, rounded outward */
    uint32_t first;       /* leaf: first triangle; inner: the left child (right = first + 1) */
    uint32_t count;       /* leaf: its triangles (>= 1); inner: 0 */
} gr_fx_node;

typedef struct gr_fx_bvh {
    const gr_fx_tri *tris;
    const gr_fx_node *nodes;
    uint32_t n_tris, n_nodes;
} gr_fx_bvh;

/* A cave triangle on the sample grid (fixed/raster.c): its polygon after
 * the near plane (n = 0, 3 or 4 vertices) in 1/256 pixel with 2^40 / z
 * (z in Q16.16), and the sample rows it may cover. */
typedef struct gr_fx_rtri {
    int32_t x[4], y[4];
    uint32_t iz[4];
    int32_t y0, y1, n;
} gr_fx_rtri;

/* A block-exponent array: value i is m[i] * 2^-sh, |m[i]| < 2^24. */
typedef struct gr_fx_block {
    const int32_t *m;
    int sh;
} gr_fx_block;

/* A Gerstner component (waves.model = gerstner): angles in turns, Q0.32
 * (wrapping as a turn does). */
typedef struct gr_fx_wave {
    int64_t kt;            /* turns per metre, Q32 */
    int64_t om;            /* turns per second, Q32 */
    uint32_t ph0, ph;      /* the phase at t = 0, and at the frame's time */
    int32_t dx, dz, a, qa; /* direction, amplitude, Q A: Q16.16 */
    int32_t ak, qak;       /* A k, Q A k: Q16.16 */
} gr_fx_wave;

typedef struct gr_fx {
    int width, height, samples;
    int sub_w, sub_h;     /* the sample grid: S width x S height */
    int rs;               /* radiance = value * 2^-rs */
    gr_aov aov;
    /* the camera of the sample grid: per column and row the slopes of
     * its rays (Q16.16) */
    int32_t cam_pos[3], cam_fwd[3], cam_right[3], cam_up[3];
    const int32_t *sx, *sy;
    int64_t kx8, ky8;          /* 1/256 pixels per unit of slope, across and up */
    /* primary visibility: 1 the rasterizer (rtri, one a triangle), 0
     * camera rays (--primary raycast, or a polygon past the guard band) */
    int raster;
    const gr_fx_rtri *rtri;
    /* the cave */
    gr_fx_bvh bvh;
    const uint32_t *idx;       /* the mesh's, 3 a triangle */
    uint32_t n_verts;
    const int32_t *vpos;       /* 3 a vertex, Q16.16 */
    const int32_t *vnormal;    /* 3 a vertex, Q16.16 unit */
    const uint32_t *skyvis;    /* 6 a vertex (both sides): irradiance, radiance units */
    const uint32_t *waterlight; /* likewise, or NULL */
    int32_t albedo_pi[3];      /* cave.albedo / pi, Q16.16 */
    uint32_t ambient[3];       /* cave.ambient, irradiance in radiance units */
    /* the sky seen along a direction: an octahedral table (sky_n^2 texels,
     * 3 each) and the sun's disc */
    int sky_n;
    const uint32_t *sky;
    int32_t sun_dir[3];        /* Q16.16 */
    uint32_t sun_cos_r;        /* cos of the disc's radius, Q2.30; 2^30: a delta sun */
    uint32_t sun_rad[3];       /* the disc's radiance (saturated) */
    uint32_t sun_irr[3];       /* the sun's irradiance, radiance units */
    const uint32_t *fresnel;   /* F(c), c = i / 1024, i = 0 .. 1024, Q2.30 */
    int black_reflection;
    /* the wavy normal for reflection (0 waves: a flat sea), the calm
     * cave's factor (calm < 1: inside the box bx0..bx1, bz0..bz1 and a
     * smoothstep across blend metres) */
    int n_waves;
    gr_fx_wave waves[GR_GERSTNER_MAX];
    int32_t calm, bx0, bz0, bx1, bz1, blend;
    /* the transport (has_tr: render.method = fast) */
    int has_tr, physical, underwater, steps, nc;
    int32_t ior, inv_ior, depth;          /* Q16.16 */
    int32_t sigma_t[3], sigma_s[3], vol_rate[3]; /* 1/m, Q16.16 */
    int32_t floor_fr[3];                  /* water.floor_albedo / pi */
    int32_t x0, z0, x1, z1;               /* the grids' extent */
    int fnx, fnz, vnx, vnz, vny;
    int32_t fsx, fsz, vsx, vsz, vsy;      /* grid nodes per metre, Q16.16 */
    gr_fx_block floor_e, vol_e, table, sky_w;
    /* the fields read with the rock as a wall (the float build's masks,
     * gr_transport.wall_*; NULL: the plain weights) */
    const uint8_t *wall_node, *wall_fsub, *wall_vsub;
    /* past the extent, toward the open water's fields (after the grids'
     * points in floor_e and vol_e) over 1 / open_inv metres (Q16.16) */
    int open_ready;
    int32_t open_inv;
    const uint32_t *phase;     /* HG at cos = -1 + i / 1024, i = 0 .. 2048, Q16.16 */
    int sun_up;
    int32_t sun_w[3];          /* the refracted sun, Q16.16 */
    uint32_t sun_e[3];         /* its irradiance under the surface, radiance units */
    int sun_disc;              /* 1: the 16-direction pattern, 0: the centre */
    int32_t pat_a[16][3], pat_w[16][3];
    /* the sun map (NULL: traced): the float build's 16-bit codes (0: the
     * air blocked; k: the first rock's distance down the refracted ray in
     * [(k - 1) unit, k unit), 65535: beyond), a distance within its
     * texel's band traced again; unit in Q32.32 metres; and the sun grid
     * (NULL: none), Q16.16 */
    const uint16_t *sun_map;
    int32_t sm_x0, sm_z0, sm_dx, sm_dz, sm_inv_dx, sm_inv_dz;
    int64_t sm_unit;
    const int32_t *sun_grid;
    /* tone mapping: the 8-bit value of radiance v is the number of
     * thresholds <= v */
    uint32_t tone_at[255];
    uint64_t tone0[255];       /* the same at 0 stops (gr_fx_set_stops) */
} gr_fx;

/* Bytes gr_fx_init needs for r (set up and prepared, render.method fast
 * or first_light). GR_OK, or GR_EINVAL with the reason when the frame
 * uses something the integer path does not render. */
GR_API gr_status gr_fx_size(const gr_renderer *r, size_t *bytes, gr_error *err);

/* Converts r (which may be discarded afterwards: fx keeps no pointer into
 * it) into fx, in mem[0 .. size) (any alignment), with exposure_stops
 * and tone for the 8-bit output. Floating point, once. */
GR_API gr_status gr_fx_init(gr_fx *fx, const gr_renderer *r, float exposure_stops, gr_tone tone,
                            void *mem, size_t size, gr_error *err);

/* ---- per frame: integers only ---- */

/* The waves at time t seconds (Q16.16, from 0 to 9 hours) for the frames
 * after it. */
GR_API void gr_fx_set_time(gr_fx *fx, int32_t t_q16);

/* Bytes of the scratch gr_fx_rows needs (a sample row's visibility and a
 * pixel row's sums), 8-aligned. */
GR_API size_t gr_fx_scratch_bytes(const gr_fx *fx);

/* Pixels of rows [y0, y1): 3 radiance values each (units 2^-fx->rs), row
 * after row, into rad; scratch: gr_fx_scratch_bytes, 8-aligned, one a
 * thread. Thread-safe on disjoint rows. */
GR_API void gr_fx_rows(const gr_fx *fx, int y0, int y1, uint32_t *rad, void *scratch);

/* n radiance values to 8-bit sRGB (fx's exposure and tone curve). */
GR_API void gr_fx_tonemap(const gr_fx *fx, const uint32_t *rad, size_t n, uint8_t *out);

/* The automatic exposure of n pixels (3 values each) in stops, Q16.16:
 * the log-average luminance as middle grey (as gr_image_auto_exposure);
 * and setting the exposure from stops in Q16.16. */
GR_API int32_t gr_fx_auto_stops(const gr_fx *fx, const uint32_t *rad, size_t n_px);
GR_API void gr_fx_set_stops(gr_fx *fx, int32_t stops_q16);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_FIXED_H */
