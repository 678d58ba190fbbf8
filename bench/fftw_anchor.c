/*
 * fftw_anchor.c - FFTW 3 (single precision) as the FFT anchor of `grotto
 * bench raster` (bench/raster_anchor.h): fftwf_plan_dft_2d, in place,
 * forward, FFTW_MEASURE, on the same 256 x 256 data our gr_fft_2d gets.
 * Compiled into the CLI only (GR_FFTW=1 when the Makefile finds <fftw3.h>
 * and -lfftw3f); with GR_FFTW=0 a stub that reports FFTW as not installed.
 * The library never links it.
 */
#include "raster_anchor.h"

#include <stddef.h>

#ifndef GR_FFTW
#define GR_FFTW 0
#endif

#if GR_FFTW

#include <stdlib.h>
/* fftw3.h is not written for -Wpedantic -Wstrict-prototypes; keep its
 * warnings out of ours. */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wstrict-prototypes"
#include <fftw3.h>
#pragma GCC diagnostic pop

struct fft_anchor {
    int n;
    fftwf_complex *buf;
    fftwf_plan plan;
};

int fft_anchor_available(void) { return 1; }

const char *fft_anchor_name(void)
{
    /* fftwf_version is "fftw-3.3.10-sse2-avx"; keep the version only. */
    static char name[64];
    const char *v = fftwf_version;
    size_t i, k = 0;
    if (name[0] == '\0') {
        if (v[0] == 'f' && v[1] == 'f' && v[2] == 't' && v[3] == 'w' && v[4] == '-') {
            v += 5;
        }
        for (i = 0; v[i] != '\0' && v[i] != '-' && k + 1 < sizeof name - 6; i++) {
            name[5 + k++] = v[i];
        }
        name[0] = 'F';
        name[1] = 'F';
        name[2] = 'T';
        name[3] = 'W';
        name[4] = ' ';
        name[5 + k] = '\0';
    }
    return name;
}

fft_anchor *fft_anchor_create(int n, int quick, double (*now)(void), double *plan_ms)
{
    fft_anchor *a = (fft_anchor *)calloc(1, sizeof *a);
    double t0;
    *plan_ms = 0.0;
    if (a == NULL) {
        return NULL;
    }
    a->n = n;
    a->buf = (fftwf_complex *)fftwf_malloc(sizeof(fftwf_complex) * (size_t)n * (size_t)n);
    if (a->buf == NULL) {
        free(a);
        return NULL;
    }
    t0 = now();
    /* FFTW_MEASURE overwrites the buffer while it plans: the caller loads
     * the data afterwards. */
    a->plan = fftwf_plan_dft_2d(n, n, a->buf, a->buf, FFTW_FORWARD,
                                quick ? FFTW_ESTIMATE : FFTW_MEASURE);
    *plan_ms = (now() - t0) * 1e3;
    if (a->plan == NULL) {
        fftwf_free(a->buf);
        free(a);
        return NULL;
    }
    return a;
}

void fft_anchor_load(fft_anchor *a, const float *re, const float *im)
{
    size_t i, m = (size_t)a->n * (size_t)a->n;
    for (i = 0; i < m; i++) {
        a->buf[i][0] = re[i];
        a->buf[i][1] = im[i];
    }
}

void fft_anchor_scale(fft_anchor *a, float f)
{
    size_t i, m = (size_t)a->n * (size_t)a->n;
    for (i = 0; i < m; i++) {
        a->buf[i][0] *= f;
        a->buf[i][1] *= f;
    }
}

void fft_anchor_run(fft_anchor *a) { fftwf_execute(a->plan); }

void fft_anchor_result(const fft_anchor *a, float *re, float *im)
{
    size_t i, m = (size_t)a->n * (size_t)a->n;
    for (i = 0; i < m; i++) {
        re[i] = a->buf[i][0];
        im[i] = a->buf[i][1];
    }
}

void fft_anchor_free(fft_anchor *a)
{
    if (a == NULL) {
        return;
    }
    fftwf_destroy_plan(a->plan);
    fftwf_free(a->buf);
    free(a);
}

#else /* GR_FFTW */

int fft_anchor_available(void) { return 0; }

const char *fft_anchor_name(void) { return "FFTW: not installed (apt-get install libfftw3-dev)"; }

fft_anchor *fft_anchor_create(int n, int quick, double (*now)(void), double *plan_ms)
{
    (void)n;
    (void)quick;
    (void)now;
    *plan_ms = 0.0;
    return NULL;
}

void fft_anchor_load(fft_anchor *a, const float *re, const float *im)
{
    (void)a;
    (void)re;
    (void)im;
}

void fft_anchor_scale(fft_anchor *a, float f)
{
    (void)a;
    (void)f;
}

void fft_anchor_run(fft_anchor *a) { (void)a; }

void fft_anchor_result(const fft_anchor *a, float *re, float *im)
{
    (void)a;
    (void)re;
    (void)im;
}

void fft_anchor_free(fft_anchor *a) { (void)a; }

#endif /* GR_FFTW */
