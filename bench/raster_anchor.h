/*
 * bench/raster_anchor.h - the reference engines of `grotto bench raster`:
 * Mesa's llvmpipe through OSMesa (bench/osmesa_anchor.c, GR_OSMESA=1) for
 * the rasterizer, FFTW 3 in single precision (bench/fftw_anchor.c,
 * GR_FFTW=1) for the FFT. Without the Debian packages each file is a stub
 * that says how to get them. Benchmark anchors only: the library never
 * depends on them.
 * Threads: call these from one thread (a GL context is current on the
 * thread that made it).
 */
#ifndef GROTTO_BENCH_RASTER_ANCHOR_H
#define GROTTO_BENCH_RASTER_ANCHOR_H

#include "grotto/geom.h"

/* ---- llvmpipe (OSMesa) ---------------------------------------------------- */

typedef struct gl_anchor gl_anchor;

/* 1 when built with OSMesa, else 0. */
int gl_anchor_available(void);

/* "<GL_RENDERER>, GL <GL_VERSION>" once a context exists ("llvmpipe (LLVM
 * 15.0.6, 256 bits), GL 4.5 (Compatibility Profile) Mesa 22.3.6"), "OSMesa"
 * before, or "llvmpipe: not installed (apt-get install libosmesa6-dev)". */
const char *gl_anchor_name(void);

/* An RGBA context with a 24-bit depth buffer (OSMesaCreateContextExt(
 * OSMESA_RGBA, 24, 0, 0, NULL)) made current on a width x height buffer it
 * owns. threads > 0 sets LP_NUM_THREADS (llvmpipe's rasterizer threads) when
 * the environment does not, so the anchor runs on as many threads as our
 * all-threads run. NULL when not available or on failure. */
gl_anchor *gl_anchor_create(int width, int height, int threads);

/* Loads the projection (column-major 4x4, OpenGL conventions) and the
 * modelview matrix (world to eye). */
void gl_anchor_matrices(gl_anchor *a, const float proj[16], const float view[16]);

/* One frame: clears colour and depth, draws every triangle of meshes[0 ..
 * n) from client vertex arrays (glVertexPointer + glDrawElements,
 * GL_UNSIGNED_INT), depth test on, no culling, no lighting, and waits for
 * it (glFinish). */
void gl_anchor_draw(gl_anchor *a, const gr_mesh *meshes, int n);

/* Pixels the last frame covered (alpha written), for a sanity check
 * against our G-buffer's coverage. */
long gl_anchor_covered(gl_anchor *a);

void gl_anchor_free(gl_anchor *a);

/* ---- FFTW ----------------------------------------------------------------- */

typedef struct fft_anchor fft_anchor;

/* 1 when built with FFTW, else 0. */
int fft_anchor_available(void);

/* "FFTW <version>" or "FFTW: not installed (apt-get install libfftw3-dev)". */
const char *fft_anchor_name(void);

/* An in-place forward n x n complex plan (fftwf_plan_dft_2d, FFTW_MEASURE,
 * or FFTW_ESTIMATE when quick, to keep a smoke run short) over an
 * interleaved buffer it owns. *plan_ms: the planning time. NULL when not
 * available or on failure. */
fft_anchor *fft_anchor_create(int n, int quick, double (*now)(void), double *plan_ms);

/* Copies split re[], im[] (n * n each, row-major) into the buffer. */
void fft_anchor_load(fft_anchor *a, const float *re, const float *im);

/* Multiplies the buffer by f (between timed transforms, so the data stay
 * at one magnitude without being reloaded). */
void fft_anchor_scale(fft_anchor *a, float f);

/* The transform, in place (fftwf_execute). */
void fft_anchor_run(fft_anchor *a);

/* Copies the buffer out, split. */
void fft_anchor_result(const fft_anchor *a, float *re, float *im);

void fft_anchor_free(fft_anchor *a);

#endif /* GROTTO_BENCH_RASTER_ANCHOR_H */
