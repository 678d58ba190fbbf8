/*
 * grotto/water.h - the moving sea surface: wave models (flat, Gerstner,
 * Tessendorf's spectral ocean), the radix-2 FFT the spectral ocean is
 * synthesised with, the calm-cave attenuation, and the triangle grid the
 * rasterizer draws. docs/water.md has the formulas and their sources.
 *
 * Pure computation (compiled freestanding): no libc, no libm, no
 * allocation. Every variable-size object is built into caller memory after
 * a size query. Coordinates: metres, right-handed, y up, the still water at
 * y = 0; time in seconds.
 *
 * Determinism: everything here is built from +, -, *, /, the IEEE square
 * root and grotto's own math (core.h), evaluated in a fixed order, so with
 * -ffp-contract=off the results are the same bits on every compiler,
 * architecture and thread count. Random amplitudes are a pure function of
 * (seed, wave index), never of memory, time of day or scheduling.
 */
#ifndef GROTTO_WATER_H
#define GROTTO_WATER_H

#include "grotto/core.h"
#include "grotto/raster.h"
#include "grotto/scene.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- the FFT -------------------------------------------------------------- */

#define GR_FFT_MAX_LOG2 16 /* the largest transform: 2^16 points */

/* A plan for n-point transforms (n a power of two, 1..2^16): the twiddle
 * factors w_j = exp(-2 pi i j / n), j < n/2 (computed in double with
 * gr_cos/gr_sin, then rounded to float), and the bit-reversal permutation.
 * The tables live in caller memory (gr_fft_plan_init); the struct only
 * points at them, so it may be copied while that memory lives. Read-only
 * after init: any number of threads may use one plan at once. */
typedef struct gr_fft_plan {
    int n;              /* points, a power of two */
    int log2n;          /* log2(n) */
    const float *tw_re; /* n/2 entries: cos(2 pi j / n) */
    const float *tw_im; /* n/2 entries: -sin(2 pi j / n) */
    const uint32_t *rev; /* n entries: the bit reversal of j in log2n bits */
} gr_fft_plan;

/* Bytes of caller memory a plan for n points needs; 0 if n is not a power
 * of two in [1, 2^16]. */
GR_API size_t gr_fft_plan_size(int n);

/* Builds a plan for n points into mem[0 .. size) (aligned for float).
 * GR_OK; GR_EINVAL when n is not a power of two in [1, 2^16], p or mem is
 * NULL, or mem is misaligned; GR_ERANGE when size < gr_fft_plan_size(n).
 * The tables are the same bits on every platform. */
GR_API gr_status gr_fft_plan_init(gr_fft_plan *p, int n, void *mem, size_t size, gr_error *err);

/* In-place complex transform of n = p->n points held split: re[j], im[j].
 * Forward (inverse = 0): X_k = sum_j x_j exp(-2 pi i j k / n); inverse
 * (inverse = 1): the same with exp(+...). Neither scales: inverse(forward
 * (x)) = n x. Iterative radix-2, decimation in time after a bit-reversal
 * permutation (Cooley & Tukey 1965). Cannot fail; re and im must not
 * overlap. */
GR_API void gr_fft_1d(const gr_fft_plan *p, float *re, float *im, int inverse);

/* In-place 2-D transform of an n x n array (n = p->n), row-major:
 * element (row r, column c) at [r * n + c]. X_{u,v} = sum_{r,c} x_{r,c}
 * exp(-+2 pi i (r u + c v) / n), unscaled like gr_fft_1d. Transforms the
 * columns (every butterfly a loop over a contiguous row, which compilers
 * vectorise), transposes, transforms again and transposes back. Cannot
 * fail. */
GR_API void gr_fft_2d(const gr_fft_plan *p, float *re, float *im, int inverse);

/* ---- waves ---------------------------------------------------------------- */

#define GR_WAVES_G 9.81 /* m/s^2 (a double): the gravity of the dispersion relation */
#define GR_WAVES_STEEP_MAX 0.95f /* the limit sum Q_i k_i A_i is scaled down to */

/* The wave state: the parameters resolved from a gr_waves_desc, plus, for
 * the spectral ocean, the initial amplitudes and the patch of the current
 * time. Opaque; built into caller memory by gr_waves_init, which holds
 * every table it points at. Not movable (it points into itself). */
typedef struct gr_waves gr_waves;

/* Bytes of caller memory gr_waves_init needs for desc (the spectral patch
 * and its FFT tables dominate: about 45 N^2 bytes for resolution N, 2.9 MB
 * for N = 256);
 * 0 when desc is NULL or its model or resolution is invalid. */
GR_API size_t gr_waves_size_bytes(const gr_waves_desc *desc);

/* Builds the wave state for desc and seed into mem[0 .. size) (aligned for
 * pointers and floats; any malloc'ed block is). *out points into mem.
 * Gerstner: when sum_i Q_i k_i A_i exceeds GR_WAVES_STEEP_MAX every Q_i is
 * scaled by the same factor so the sum equals the limit (no loops);
 * gr_waves_steepness_scale reports the factor, so a caller can say so.
 * Spectrum: the Gaussian amplitudes, a pure function of (seed, kx, kz).
 * The state is at t = 0 after init. GR_OK; GR_EINVAL for NULL arguments,
 * a misaligned mem or a desc outside the ranges of docs/scene.md (the
 * message names the key); GR_ERANGE when size is too small. On failure
 * *out is NULL. */
GR_API gr_status gr_waves_init(const gr_waves_desc *desc, uint32_t seed, void *mem, size_t size,
                               gr_waves **out, gr_error *err);

/* Moves the waves to time t (seconds, finite; any sign). For the spectral
 * ocean this synthesises the patch (height, slopes, choppy displacement
 * and its derivatives: 2 or 4 2-D FFTs); for the others it only stores
 * the per-component phases. Not thread-safe with gr_waves_sample on the
 * same state; cannot fail (a non-finite t is taken as 0). */
GR_API void gr_waves_update(gr_waves *w, double t);

/* The displaced surface point whose rest position is (x, 0, z), and its
 * unit normal (n.y > 0 unless the surface folds over), at the time of the
 * last update. Gerstner: exact; spectrum: bilinear in the FFT patch (the
 * slopes interpolated, the normal from them, normalised), tiled with the
 * patch's period, so z and z + patch give the same bits whenever both are
 * exact in float (e.g. dyadic x, z and patch sizes). The calm-cave factor
 * scales the displacement, and the normal accounts for its gradient.
 * Thread-safe (read-only). pos or nrm may be NULL. */
GR_API void gr_waves_sample(const gr_waves *w, gr_real x, gr_real z, gr_vec3 *pos, gr_vec3 *nrm);

/* The calm-cave factor at rest position (x, z): 1 outside, desc->calm
 * deep inside the box, a smoothstep across calm_blend metres outside the
 * box's edges. In [min(calm, 1), 1]. */
GR_API gr_real gr_waves_calm_factor(const gr_waves *w, gr_real x, gr_real z);

/* 1 when the Gerstner steepness was within the limit, else the factor in
 * (0, 1) every Q_i was multiplied by. 1 for the other models. */
GR_API gr_real gr_waves_steepness_scale(const gr_waves *w);

/* The model gr_waves_init was given. */
GR_API gr_wave_model gr_waves_model(const gr_waves *w);

/* The spectral patch, after gr_waves_update: n x n texels (row r = z,
 * column c = x, texel spacing patch / n), each field a plane of n*n
 * floats: 0 height h, 1 dh/dx, 2 dh/dz, 3 Dx, 4 Dz, 5 dDx/dx, 6 dDz/dz,
 * 7 dDx/dz (metres and dimensionless; D without the choppy factor and
 * without the calm factor). Returns the pointer to field 0 (fields are
 * n*n floats apart), and n and the patch size in m; NULL (and 0) for the
 * other models. For tests and tools. */
GR_API const float *gr_waves_patch(const gr_waves *w, int *n, gr_real *patch);

/* ---- the surface grid ----------------------------------------------------- */

/* Vertex and triangle counts of an n x n grid: n^2 and 2 (n-1)^2. 0 and 0
 * unless 2 <= n <= 4096. */
GR_API void gr_water_grid_counts(int n, size_t *n_verts, size_t *n_tris);

/* Builds the n x n grid over the rest rectangle [x0, x1] x [z0, z1] (x0 <
 * x1, z0 < z1): vertex (i, j), i along x, j along z, at index j * n + i,
 * rest position x = x0 + (x1 - x0) i / (n - 1) (exactly x1 at the last),
 * displaced with gr_waves_sample (pos[], nrm[]). idx gets 3 indices per
 * triangle, two triangles per cell, counter-clockwise seen from above
 * (+y): the geometric normal of every triangle of the rest grid points up.
 * Adjacent cells share vertices, so there are no cracks. GR_OK; GR_EINVAL
 * for NULL arguments, n outside [2, 4096] or an empty rectangle. */
GR_API gr_status gr_water_grid_build(const gr_waves *w, int n, gr_real x0, gr_real z0, gr_real x1,
                                     gr_real z1, gr_vec3 *pos, gr_vec3 *nrm, uint32_t *idx,
                                     gr_error *err);

/* Rows [j0, j1) of gr_water_grid_build's vertices (the same arguments;
 * pos and nrm are the whole n * n arrays, only rows j0 .. j1 - 1 are
 * written): the same bits. Each vertex depends on its rest position and
 * the waves only, so row ranges may be built concurrently (after
 * gr_waves_update), and a caller that keeps the indices (they depend on n
 * only: gr_water_grid_indices) rebuilds just the vertices each frame. GR_OK;
 * GR_EINVAL as gr_water_grid_build, or for rows outside
 * 0 <= j0 <= j1 <= n. */
GR_API gr_status gr_water_grid_vertices(const gr_waves *w, int n, gr_real x0, gr_real z0,
                                        gr_real x1, gr_real z1, int j0, int j1, gr_vec3 *pos,
                                        gr_vec3 *nrm, gr_error *err);

/* The 6 (n - 1)^2 indices gr_water_grid_build writes for an n x n grid.
 * GR_OK; GR_EINVAL for a NULL idx or n outside [2, 4096]. */
GR_API gr_status gr_water_grid_indices(int n, uint32_t *idx, gr_error *err);

/* A strip of the grid, for a caller that holds a few rows at a time (the
 * renderer): gr_water_grid_vertices of rows [j0, j1) with row j at
 * pos[(j - j0) n] (the same bits), and the first 6 (n - 1) rows indices
 * of gr_water_grid_indices, which are every strip's of rows + 1 vertex
 * rows (strip triangle t is the grid's j0 2 (n - 1) + t). GR_OK; GR_EINVAL
 * as those, or for rows outside [0, n - 1]. */
GR_API gr_status gr_water_grid_strip(const gr_waves *w, int n, gr_real x0, gr_real z0,
                                     gr_real x1, gr_real z1, int j0, int j1, gr_vec3 *pos,
                                     gr_vec3 *nrm, gr_error *err);
GR_API gr_status gr_water_grid_strip_indices(int n, int rows, uint32_t *idx, gr_error *err);

/* The rest rectangle of water a camera can see within max_dist metres
 * (horizontal distance from the camera): the bounding box of where the
 * frustum's corner and edge rays meet y = 0, each clipped to max_dist, and
 * the camera's own footprint; rays that do not descend reach max_dist.
 * The border is sampled at 8 points per image edge, so the box may miss
 * a sliver (< 1% of max_dist) of the clipped arc, and wave heights and
 * choppy displacement are not included: pad by the largest amplitude.
 * Returns 1 and the box; 0 when max_dist is not positive (the box is the
 * camera's point) or cam is NULL (the box is +-max_dist about 0). */
GR_API int gr_water_grid_extent(const gr_camera *cam, gr_real max_dist, gr_real *x0, gr_real *z0,
                                gr_real *x1, gr_real *z1);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_WATER_H */
