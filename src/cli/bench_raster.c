/*
 * bench_raster.c - `grotto bench raster`: how fast primary visibility and
 * the moving sea are made (issue 5, item 4; docs/bench.md says how to read
 * it).
 *
 * The scene: the default camera (gr_scene_default, gr_camera_init) at
 * 640x480; the 256x256 water grid of the spectral ocean (the scene's
 * [waves] with model = spectrum and a 256-point FFT, at t = 0) over the
 * water the camera sees within 200 m (gr_water_grid_extent), plus the
 * built-in cave. Measured, each the median of --runs:
 *   - gr_raster_transform of every vertex (one thread; all threads over
 *     vertex ranges);
 *   - gr_raster_band: one band of 480 rows (one thread), and bands of 32
 *     rows (one thread; all threads, OpenMP over bands, each thread its own
 *     G-buffer band);
 *   - the same bands drawn from per-frame bins (gr_raster_bin on one
 *     thread, then gr_raster_band_binned per band), the bin step alone
 *     (also as gr_raster_bin_classify of triangle ranges on the team and
 *     gr_raster_bin_finish), and the frame that way (transform + bin +
 *     binned bands);
 *   - the frame, transform plus bands of 32, and its triangles/s;
 *   - the ocean: gr_waves_update of the spectral patch and
 *     gr_water_grid_build (one thread), and the grid's vertices alone
 *     (gr_water_grid_vertices, row ranges on all threads: what `grotto
 *     render` redoes each frame);
 *   - our gr_fft_2d forward on 256x256 complex.
 * In the same run, when the CLI was built with them (bench/raster_anchor.h):
 * Mesa's llvmpipe through OSMesa drawing the same triangles through the
 * same projection (a frame: clear, draw, glFinish), and FFTW's
 * fftwf_plan_dft_2d (FFTW_MEASURE) on the same data, as time ratios
 * ours / anchor (below 1: ours is faster).
 * Every measurement is timed interleaved with every other (one run of each
 * in turn, after one untimed warm-up each), so a change of the machine's
 * load hits all of them alike and the ratios stay fair.
 *
 * A benchmark, not a test: it never fails on a number. It does check that
 * bands of 32 rows, binned or not, give the same G-buffer bytes as one band
 * of 480, and bins made on all threads gr_raster_bin's bytes (the
 * rasterizer's promises; a difference is a bug and exits 1).
 */
#include "bench_int.h"
#include "cli.h"
#include "grotto/raster.h"
#include "grotto/water.h"

#include "../../bench/raster_anchor.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if GR_OPENMP
#include <omp.h>
#endif

void cli_help_bench_raster(void)
{
    printf("usage: grotto bench raster [--json] [--runs N] [--threads N] [--quick]\n"
           "\n"
           "Benchmarks primary visibility and the sea at 640x480 with the default camera:\n"
           "the 256x256 spectral-ocean grid plus the built-in cave rasterized into the\n"
           "G-buffer (transform, one band of 480 rows, bands of 32 rows, plain and from\n"
           "per-frame bins; ms per frame and triangles/s on one thread and on all\n"
           "threads), the ocean update (spectral\n"
           "patch, 256-point FFT) and the grid build, and our 256x256 FFT. Compares, in\n"
           "the same run, with Mesa's llvmpipe (libosmesa6-dev) on the same triangles and\n"
           "with FFTW (libfftw3-dev) on the same FFT when built with them. See\n"
           "docs/bench.md.\n"
           "\n"
           "  --json          one JSON object on stdout instead of the table\n"
           "  --runs N        timed runs per measurement, the median is reported (default 5)\n"
           "  --threads N     threads for the all-threads runs (default: all cores)\n"
           "  --quick         a smoke run: 1 run, few FFT repetitions, FFTW_ESTIMATE\n");
}

/* ---- settings ------------------------------------------------------------ */

#define RB_WIDTH 640
#define RB_HEIGHT 480
#define RB_BAND 32            /* rows of a band in the banded runs */
#define RB_FFT_N 256          /* the paper's grid, the FFT's size */
#define RB_MAX_DIST 200.0f    /* m: the water grid's reach */
#define RB_FFT_REPS 20        /* transforms per FFT run (each ~0.1-1 ms) */
#define RB_FFT_REPS_QUICK 2
#define RB_XF_CHUNKS 16       /* vertex ranges of the all-threads transform */
#define RB_GL_FAR 1000.0f     /* m: llvmpipe needs a far plane; ours has none */
#define RB_MAX_RUNS 1000

/* The measurements, in the order they are timed in each run. */
enum {
    M_XF_1,
    M_XF_N,
    M_FULL_1,
    M_B32_1,
    M_B32_N,
    M_FRAME_1,
    M_FRAME_N,
    M_BIN,
    M_BIN_N,
    M_BB32_1,
    M_BB32_N,
    M_BFRAME_1,
    M_BFRAME_N,
    M_GL,
    M_WAVES,
    M_GRID,
    M_GRID_N,
    M_FFT,
    M_FFTW,
    M_COUNT
};

typedef struct rb {
    int runs, threads, fft_reps;
    /* the frame */
    gr_camera cam;
    gr_raster_frame fr;
    gr_real x0, z0, x1, z1; /* the grid's rest rectangle */
    int grid_n;
    gr_mesh grid, cave;
    gr_mesh both[2]; /* grid and cave, for the anchor */
    gr_vec3 *grid_pos, *grid_nrm, *cave_v;
    uint32_t *grid_idx, *cave_idx;
    gr_raster_vertex *xf_grid, *xf_cave;
    gr_raster_mesh rm[2];
    gr_gbuffer full;   /* one band of every row */
    void *full_mem;
    gr_gbuffer *band;  /* per thread: a band of RB_BAND rows */
    void **band_mem;
    int n_band;
    void *bin_mem;     /* gr_raster_bin's memory, bands of RB_BAND */
    size_t bin_size;
    gr_raster_bins bins;
    /* the ocean: the state, and the grid build's own output arrays (the
     * timed builds run at other times than the frame's t = 0) */
    gr_waves *waves;
    void *waves_mem;
    double t;
    gr_vec3 *tb_pos, *tb_nrm;
    uint32_t *tb_idx;
    /* the FFT */
    gr_fft_plan plan;
    void *plan_mem;
    float *src_re, *src_im, *re, *im;
    /* the anchors (NULL when absent) */
    gl_anchor *gl;
    fft_anchor *fftw;
    double fftw_plan_ms;
} rb;

/* ---- the timed pieces ----------------------------------------------------- */

/* Every vertex of both meshes through the frame's transform: ranges of the
 * grid on the team, the cave as one more range. */
static void do_transform(rb *b, int nthr)
{
    long c;
    uint32_t nv = b->grid.n_verts, step = (nv + RB_XF_CHUNKS - 1u) / RB_XF_CHUNKS;
    (void)nthr;
#if GR_OPENMP
#pragma omp parallel for schedule(static) num_threads(nthr) if (nthr > 1)
#endif
    for (c = 0; c <= RB_XF_CHUNKS; c++) {
        if (c == RB_XF_CHUNKS) {
            gr_raster_transform(&b->fr, b->cave.verts, b->cave.n_verts, b->xf_cave);
        } else {
            uint32_t lo = (uint32_t)c * step, hi = lo + step;
            hi = (hi > nv) ? nv : hi;
            if (lo < hi) {
                gr_raster_transform(&b->fr, b->grid.verts + lo, hi - lo, b->xf_grid + lo);
            }
        }
    }
}

/* The grid's vertices for a new time, as `grotto render` moves them each
 * frame (its indices, which depend on the size only, stay): RB_XF_CHUNKS
 * row ranges on the team. */
static void do_grid_rows(rb *b, int nthr)
{
    long c;
    (void)nthr;
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthr) if (nthr > 1)
#endif
    for (c = 0; c < RB_XF_CHUNKS; c++) {
        int j0 = (int)(((long)b->grid_n * c) / RB_XF_CHUNKS);
        int j1 = (int)(((long)b->grid_n * (c + 1)) / RB_XF_CHUNKS);
        (void)gr_water_grid_vertices(b->waves, b->grid_n, b->x0, b->z0, b->x1, b->z1, j0, j1,
                                     b->tb_pos, b->tb_nrm, NULL);
    }
}

/* The image in bands of RB_BAND rows, each thread into its own G-buffer.
 * Returns the number of bands that failed (0: the inputs were checked
 * before any timing, so never). */
static int do_bands(rb *b, int nthr)
{
    int nb = (RB_HEIGHT + RB_BAND - 1) / RB_BAND, k, fails = 0;
    (void)nthr;
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthr) if (nthr > 1) reduction(+ : fails)
#endif
    for (k = 0; k < nb; k++) {
        int me = 0, y0 = k * RB_BAND, y1 = y0 + RB_BAND;
#if GR_OPENMP
        me = omp_get_thread_num();
#endif
        y1 = (y1 > RB_HEIGHT) ? RB_HEIGHT : y1;
        fails += gr_raster_band(&b->fr, b->rm, 2, y0, y1, &b->band[me], NULL) != GR_OK;
    }
    return fails;
}

/* The frame's bins: gr_raster_bin on one thread; on more, the
 * classification of RB_XF_CHUNKS triangle ranges on the team
 * (gr_raster_bin_classify) and the sort on one (gr_raster_bin_finish): the
 * same bins. 0 on success. */
static int do_bin(rb *b, int nthr)
{
    const uint64_t total = (uint64_t)b->grid.n_tris + b->cave.n_tris;
    long c;
    int fails = 0;
    if (nthr <= 1) {
        return gr_raster_bin(&b->fr, b->rm, 2, RB_BAND, b->bin_mem, b->bin_size, &b->bins, NULL)
               != GR_OK;
    }
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthr) reduction(+ : fails)
#endif
    for (c = 0; c < RB_XF_CHUNKS; c++) {
        uint64_t lo = (total * (uint64_t)c) / RB_XF_CHUNKS, hi = (total * (uint64_t)(c + 1)) / RB_XF_CHUNKS;
        fails += gr_raster_bin_classify(&b->fr, b->rm, 2, RB_BAND, b->bin_mem, b->bin_size, lo, hi - lo,
                                        NULL) != GR_OK;
    }
    return fails + (gr_raster_bin_finish(&b->fr, b->rm, 2, RB_BAND, b->bin_mem, b->bin_size, &b->bins,
                                         NULL) != GR_OK);
}

/* The frame's bins on one thread (gr_raster_bin, as `grotto render`:
 * on the shared machine the classification's own parallel region cost more
 * than it saved, see docs/bench.md), then the bands from them as do_bands. */
static int do_bands_binned(rb *b, int nthr)
{
    int nb = (RB_HEIGHT + RB_BAND - 1) / RB_BAND, k, fails = 0;
    (void)nthr;
    if (do_bin(b, 1) != 0) {
        return nb;
    }
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthr) if (nthr > 1) reduction(+ : fails)
#endif
    for (k = 0; k < nb; k++) {
        int me = 0;
#if GR_OPENMP
        me = omp_get_thread_num();
#endif
        fails += gr_raster_band_binned(&b->fr, b->rm, 2, &b->bins, k, &b->band[me], NULL) != GR_OK;
    }
    return fails;
}

static double run_one(rb *b, int m)
{
    double t0 = cli_now(), reps[RB_FFT_REPS];
    int k;
    switch (m) {
    case M_XF_1:
        do_transform(b, 1);
        break;
    case M_XF_N:
        do_transform(b, b->threads);
        break;
    case M_FULL_1:
        (void)gr_raster_band(&b->fr, b->rm, 2, 0, RB_HEIGHT, &b->full, NULL);
        break;
    case M_B32_1:
        (void)do_bands(b, 1);
        break;
    case M_B32_N:
        (void)do_bands(b, b->threads);
        break;
    case M_FRAME_1:
        do_transform(b, 1);
        (void)do_bands(b, 1);
        break;
    case M_FRAME_N:
        do_transform(b, b->threads);
        (void)do_bands(b, b->threads);
        break;
    case M_BIN:
        (void)do_bin(b, 1);
        break;
    case M_BIN_N:
        (void)do_bin(b, b->threads);
        break;
    case M_BB32_1:
        (void)do_bands_binned(b, 1);
        break;
    case M_BB32_N:
        (void)do_bands_binned(b, b->threads);
        break;
    case M_BFRAME_1:
        do_transform(b, 1);
        (void)do_bands_binned(b, 1);
        break;
    case M_BFRAME_N:
        do_transform(b, b->threads);
        (void)do_bands_binned(b, b->threads);
        break;
    case M_GL:
        gl_anchor_draw(b->gl, b->both, 2);
        break;
    case M_WAVES:
        /* A new time every call, as an animation asks. */
        b->t += 1.0 / 30.0;
        gr_waves_update(b->waves, b->t);
        break;
    case M_GRID:
        (void)gr_water_grid_build(b->waves, b->grid_n, b->x0, b->z0, b->x1, b->z1, b->tb_pos,
                                  b->tb_nrm, b->tb_idx, NULL);
        break;
    case M_GRID_N:
        do_grid_rows(b, b->threads);
        break;
    case M_FFT:
    case M_FFTW:
        /* Each transform timed alone. The input is loaded once; before
         * each transform (untimed) the data are scaled by 1/n, which keeps
         * random-like data at the same magnitude (a forward 2-D transform
         * multiplies it by about n) without touching any memory but the
         * buffer itself: reloading from a copy would push half of it out
         * of L2 and time the cache misses. The run's figure is the median
         * transform (a preempted one does not count). */
        if (m == M_FFT) {
            memcpy(b->re, b->src_re, sizeof(float) * RB_FFT_N * RB_FFT_N);
            memcpy(b->im, b->src_im, sizeof(float) * RB_FFT_N * RB_FFT_N);
        } else {
            fft_anchor_load(b->fftw, b->src_re, b->src_im);
        }
        for (k = 0; k < b->fft_reps; k++) {
            double s;
            if (m == M_FFT) {
                size_t j;
                for (j = 0; j < (size_t)RB_FFT_N * RB_FFT_N; j++) {
                    b->re[j] *= 1.0f / (float)RB_FFT_N;
                    b->im[j] *= 1.0f / (float)RB_FFT_N;
                }
                s = cli_now();
                gr_fft_2d(&b->plan, b->re, b->im, 0);
            } else {
                fft_anchor_scale(b->fftw, 1.0f / (float)RB_FFT_N);
                s = cli_now();
                fft_anchor_run(b->fftw);
            }
            reps[k] = cli_now() - s;
        }
        return bench_median(reps, b->fft_reps);
    default:
        break;
    }
    return cli_now() - t0;
}

/* Whether measurement m runs in this process. */
static int active(const rb *b, int m)
{
    if (m == M_GL) {
        return b->gl != NULL;
    }
    if (m == M_FFTW) {
        return b->fftw != NULL;
    }
    return 1;
}

/* Every measurement, interleaved: one untimed warm-up each (caches, page
 * faults, the OpenMP team and llvmpipe's shader compilation stay out of the
 * medians), then runs rounds of one run each. sec[m]: the median. */
static void measure_all(rb *b, double *sec)
{
    static double dt[M_COUNT][RB_MAX_RUNS];
    int r, m;
    for (m = 0; m < M_COUNT; m++) {
        sec[m] = 0.0;
        if (active(b, m)) {
            (void)run_one(b, m);
        }
    }
    for (r = 0; r < b->runs; r++) {
        for (m = 0; m < M_COUNT; m++) {
            if (active(b, m)) {
                dt[m][r] = run_one(b, m);
            }
        }
    }
    for (m = 0; m < M_COUNT; m++) {
        if (active(b, m)) {
            sec[m] = bench_median(dt[m], b->runs);
        }
    }
}

/* ---- set-up ----------------------------------------------------------------- */

/* The llvmpipe projection: glFrustum from the camera's vfov and aspect
 * with our near plane, and the view matrix (rows right, up, -fwd, eye at
 * the origin), column-major. The same pixel mapping as gr_raster_frame:
 * x_ndc = x / (z aspect tan_half_h), z the distance along fwd. */
static void gl_matrices(const rb *b, float proj[16], float view[16])
{
    const gr_camera *c = &b->cam;
    float n = b->fr.near, f = RB_GL_FAR;
    float t = n * c->tan_half_h, r = t * c->aspect;
    gr_vec3 rows[3];
    int i;
    memset(proj, 0, sizeof(float) * 16u);
    memset(view, 0, sizeof(float) * 16u);
    proj[0] = n / r;
    proj[5] = n / t;
    proj[10] = -(f + n) / (f - n);
    proj[11] = -1.0f;
    proj[14] = -(2.0f * f * n) / (f - n);
    rows[0] = c->right;
    rows[1] = c->up;
    rows[2] = gr_v3_scale(c->fwd, -1.0f);
    for (i = 0; i < 3; i++) {
        view[i] = rows[i].x;
        view[4 + i] = rows[i].y;
        view[8 + i] = rows[i].z;
        view[12 + i] = -gr_v3_dot(rows[i], c->pos);
    }
    view[15] = 1.0f;
}

static void free_rb(rb *b)
{
    int k;
    free(b->grid_pos);
    free(b->grid_nrm);
    free(b->grid_idx);
    free(b->cave_v);
    free(b->cave_idx);
    free(b->xf_grid);
    free(b->xf_cave);
    free(b->full_mem);
    for (k = 0; k < b->n_band && b->band_mem != NULL; k++) {
        free(b->band_mem[k]);
    }
    free(b->band_mem);
    free(b->band);
    free(b->bin_mem);
    free(b->waves_mem);
    free(b->tb_pos);
    free(b->tb_nrm);
    free(b->tb_idx);
    free(b->plan_mem);
    free(b->src_re);
    free(b->src_im);
    free(b->re);
    free(b->im);
    gl_anchor_free(b->gl);
    fft_anchor_free(b->fftw);
    memset(b, 0, sizeof *b);
}

static gr_status setup(rb *b, int quick, gr_error *err)
{
    gr_scene s;
    gr_waves_desc wd;
    size_t nv = 0, nt = 0, sz, gsz;
    uint32_t cv = 0, ct = 0, i;
    gr_status st;
    int k;
    uint32_t lcg = 12345u;

    gr_scene_default(&s);
    st = gr_camera_init(&b->cam, &s.camera, RB_WIDTH, RB_HEIGHT, err);
    if (st == GR_OK) {
        st = gr_raster_frame_init(&b->fr, &b->cam, NULL, err);
    }
    if (st != GR_OK) {
        return st;
    }
    /* The ocean: the scene's waves as a 256-point spectral patch. */
    wd = s.waves;
    wd.model = GR_WAVES_SPECTRUM;
    wd.resolution = RB_FFT_N;
    sz = gr_waves_size_bytes(&wd);
    b->waves_mem = cli_alloc16(sz);
    if (sz == 0 || b->waves_mem == NULL) {
        return gr_error_set(err, GR_ENOMEM, "out of memory for the waves");
    }
    st = gr_waves_init(&wd, s.render.seed, b->waves_mem, sz, &b->waves, err);
    if (st != GR_OK) {
        return st;
    }
    gr_waves_update(b->waves, 0.0);

    /* The grid over the water in view; the fixed rectangle of the default
     * view should the extent be degenerate. */
    b->grid_n = s.waves.grid;
    if (!gr_water_grid_extent(&b->cam, RB_MAX_DIST, &b->x0, &b->z0, &b->x1, &b->z1)
        || !(b->x0 < b->x1) || !(b->z0 < b->z1)) {
        b->x0 = -15.0f;
        b->x1 = 15.0f;
        b->z0 = -57.0f;
        b->z1 = 60.0f;
    }
    gr_water_grid_counts(b->grid_n, &nv, &nt);
    b->grid_pos = (gr_vec3 *)malloc(sizeof(gr_vec3) * nv);
    b->grid_nrm = (gr_vec3 *)malloc(sizeof(gr_vec3) * nv);
    b->grid_idx = (uint32_t *)malloc(sizeof(uint32_t) * 3u * nt);
    b->tb_pos = (gr_vec3 *)malloc(sizeof(gr_vec3) * nv);
    b->tb_nrm = (gr_vec3 *)malloc(sizeof(gr_vec3) * nv);
    b->tb_idx = (uint32_t *)malloc(sizeof(uint32_t) * 3u * nt);
    gr_cave_builtin_counts(&cv, &ct);
    b->cave_v = (gr_vec3 *)malloc(sizeof(gr_vec3) * cv);
    b->cave_idx = (uint32_t *)malloc(sizeof(uint32_t) * 3u * ct);
    b->xf_grid = (gr_raster_vertex *)malloc(sizeof(gr_raster_vertex) * (nv + 1u));
    b->xf_cave = (gr_raster_vertex *)malloc(sizeof(gr_raster_vertex) * cv);
    if (nv == 0 || b->grid_pos == NULL || b->grid_nrm == NULL || b->grid_idx == NULL
        || b->tb_pos == NULL || b->tb_nrm == NULL || b->tb_idx == NULL || b->cave_v == NULL
        || b->cave_idx == NULL || b->xf_grid == NULL || b->xf_cave == NULL) {
        return gr_error_set(err, GR_ENOMEM, "out of memory for the meshes");
    }
    st = gr_water_grid_build(b->waves, b->grid_n, b->x0, b->z0, b->x1, b->z1, b->grid_pos,
                             b->grid_nrm, b->grid_idx, err);
    if (st != GR_OK) {
        return st;
    }
    b->grid.verts = b->grid_pos;
    b->grid.idx = b->grid_idx;
    b->grid.n_verts = (uint32_t)nv;
    b->grid.n_tris = (uint32_t)nt;
    gr_cave_builtin_build(b->cave_v, b->cave_idx, &b->cave);
    b->both[0] = b->grid;
    b->both[1] = b->cave;

    /* What the renderer submits: the grid with its wave normals, the cave
     * with flat normals, ids one range. */
    b->rm[0].mesh = &b->grid;
    b->rm[0].normals = b->grid_nrm;
    b->rm[0].xf = b->xf_grid;
    b->rm[0].id_offset = 0;
    b->rm[0].what = GR_GB_WATER;
    b->rm[1].mesh = &b->cave;
    b->rm[1].normals = NULL;
    b->rm[1].xf = b->xf_cave;
    b->rm[1].id_offset = b->grid.n_tris;
    b->rm[1].what = GR_GB_ROCK;

    /* G-buffers: one for the whole image, one band per thread. */
    gsz = gr_gbuffer_size(RB_WIDTH, RB_HEIGHT);
    b->full_mem = cli_alloc16(gsz);
    if (b->full_mem == NULL) {
        return gr_error_set(err, GR_ENOMEM, "out of memory for the G-buffer");
    }
    st = gr_gbuffer_init(&b->full, RB_WIDTH, RB_HEIGHT, b->full_mem, gsz, err);
    if (st != GR_OK) {
        return st;
    }
    b->band = (gr_gbuffer *)calloc((size_t)b->threads, sizeof(gr_gbuffer));
    b->band_mem = (void **)calloc((size_t)b->threads, sizeof(void *));
    if (b->band == NULL || b->band_mem == NULL) {
        return gr_error_set(err, GR_ENOMEM, "out of memory for the G-buffer bands");
    }
    gsz = gr_gbuffer_size(RB_WIDTH, RB_BAND);
    for (k = 0; k < b->threads; k++) {
        b->band_mem[k] = cli_alloc16(gsz);
        b->n_band = k + 1;
        if (b->band_mem[k] == NULL) {
            return gr_error_set(err, GR_ENOMEM, "out of memory for the G-buffer bands");
        }
        st = gr_gbuffer_init(&b->band[k], RB_WIDTH, RB_BAND, b->band_mem[k], gsz, err);
        if (st != GR_OK) {
            return st;
        }
    }

    /* The bins: sized for the triangle counts. */
    b->bin_size = gr_raster_bin_size(RB_HEIGHT, RB_BAND, 2,
                                     (uint64_t)b->grid.n_tris + (uint64_t)b->cave.n_tris);
    b->bin_mem = (b->bin_size > 0) ? cli_alloc16(b->bin_size) : NULL;
    if (b->bin_mem == NULL) {
        return gr_error_set(err, GR_ENOMEM, "out of memory for the bins");
    }

    /* The FFT: a plan and deterministic input in [-1, 1). */
    sz = gr_fft_plan_size(RB_FFT_N);
    b->plan_mem = cli_alloc16(sz);
    b->src_re = (float *)malloc(sizeof(float) * RB_FFT_N * RB_FFT_N);
    b->src_im = (float *)malloc(sizeof(float) * RB_FFT_N * RB_FFT_N);
    b->re = (float *)malloc(sizeof(float) * RB_FFT_N * RB_FFT_N);
    b->im = (float *)malloc(sizeof(float) * RB_FFT_N * RB_FFT_N);
    if (b->plan_mem == NULL || b->src_re == NULL || b->src_im == NULL || b->re == NULL
        || b->im == NULL) {
        return gr_error_set(err, GR_ENOMEM, "out of memory for the FFT");
    }
    st = gr_fft_plan_init(&b->plan, RB_FFT_N, b->plan_mem, sz, err);
    if (st != GR_OK) {
        return st;
    }
    for (i = 0; i < RB_FFT_N * RB_FFT_N; i++) {
        lcg = (lcg * 1664525u) + 1013904223u;
        b->src_re[i] = (float)(lcg >> 8) * (2.0f / 16777216.0f) - 1.0f;
        lcg = (lcg * 1664525u) + 1013904223u;
        b->src_im[i] = (float)(lcg >> 8) * (2.0f / 16777216.0f) - 1.0f;
    }

    /* The anchors, when built in. */
    b->gl = gl_anchor_create(RB_WIDTH, RB_HEIGHT, b->threads);
    if (b->gl != NULL) {
        float proj[16], view[16];
        gl_matrices(b, proj, view);
        gl_anchor_matrices(b->gl, proj, view);
    }
    b->fftw = fft_anchor_create(RB_FFT_N, quick, cli_now, &b->fftw_plan_ms);
    return GR_OK;
}

/* ---- checks (untimed) ------------------------------------------------------ */

typedef struct rb_checks {
    long covered;       /* our pixels showing water or rock */
    long gl_covered;    /* llvmpipe's, -1 without it */
    int bands_match;    /* bands of RB_BAND rows give one band's bytes */
    double fft_rel_err; /* max |ours - FFTW| / max |FFTW|, -1 without it */
} rb_checks;

static int same_rows(const gr_gbuffer *a, const gr_gbuffer *band)
{
    size_t off = (size_t)band->y0 * RB_WIDTH, n = (size_t)(band->y1 - band->y0) * RB_WIDTH;
    return memcmp(a->id + off, band->id, n * sizeof(uint32_t)) == 0
           && memcmp(a->depth + off, band->depth, n * sizeof(gr_real)) == 0
           && memcmp(a->pos + off, band->pos, n * sizeof(gr_vec3)) == 0
           && memcmp(a->nrm + off, band->nrm, n * sizeof(gr_vec3)) == 0
           && memcmp(a->what + off, band->what, n) == 0;
}

static gr_status check(rb *b, rb_checks *c, gr_error *err)
{
    int y0;
    long i;
    gr_status st;
    do_transform(b, 1);
    st = gr_raster_band(&b->fr, b->rm, 2, 0, RB_HEIGHT, &b->full, err);
    if (st != GR_OK) {
        return st;
    }
    c->covered = 0;
    for (i = 0; i < (long)RB_WIDTH * RB_HEIGHT; i++) {
        c->covered += b->full.what[i] != GR_GB_NONE;
    }
    c->bands_match = 1;
    for (y0 = 0; y0 < RB_HEIGHT; y0 += RB_BAND) {
        int y1 = (y0 + RB_BAND > RB_HEIGHT) ? RB_HEIGHT : y0 + RB_BAND;
        st = gr_raster_band(&b->fr, b->rm, 2, y0, y1, &b->band[0], err);
        if (st != GR_OK) {
            return st;
        }
        c->bands_match &= same_rows(&b->full, &b->band[0]);
    }
    st = gr_raster_bin(&b->fr, b->rm, 2, RB_BAND, b->bin_mem, b->bin_size, &b->bins, err);
    for (i = 0; st == GR_OK && i < (long)b->bins.n_bands; i++) {
        st = gr_raster_band_binned(&b->fr, b->rm, 2, &b->bins, (int)i, &b->band[0], err);
        if (st == GR_OK) {
            c->bands_match &= same_rows(&b->full, &b->band[0]);
        }
    }
    if (st != GR_OK) {
        return st;
    }
    {
        /* The threaded bin (classify on the team, then finish) must give
         * gr_raster_bin's bytes: the offsets and every entry. */
        size_t used = (size_t)((const char *)(b->bins.tri__private + b->bins.n_entries)
                               - (const char *)b->bins.off__private);
        unsigned char *copy = (unsigned char *)malloc(used);
        uint32_t n_entries = b->bins.n_entries;
        if (copy == NULL) {
            return gr_error_set(err, GR_ENOMEM, "out of memory for the bin check");
        }
        memcpy(copy, b->bins.off__private, used);
        c->bands_match &= do_bin(b, b->threads) == 0 && b->bins.n_entries == n_entries
                          && memcmp(copy, b->bins.off__private, used) == 0;
        free(copy);
    }
    c->gl_covered = -1;
    if (b->gl != NULL) {
        gl_anchor_draw(b->gl, b->both, 2);
        c->gl_covered = gl_anchor_covered(b->gl);
    }
    c->fft_rel_err = -1.0;
    if (b->fftw != NULL) {
        size_t n = (size_t)RB_FFT_N * RB_FFT_N, k;
        float *fr = (float *)malloc(sizeof(float) * n), *fi = (float *)malloc(sizeof(float) * n);
        double dmax = 0.0, vmax = 0.0;
        if (fr == NULL || fi == NULL) {
            free(fr);
            free(fi);
            return gr_error_set(err, GR_ENOMEM, "out of memory for the FFT check");
        }
        memcpy(b->re, b->src_re, sizeof(float) * n);
        memcpy(b->im, b->src_im, sizeof(float) * n);
        gr_fft_2d(&b->plan, b->re, b->im, 0);
        fft_anchor_load(b->fftw, b->src_re, b->src_im);
        fft_anchor_run(b->fftw);
        fft_anchor_result(b->fftw, fr, fi);
        for (k = 0; k < n; k++) {
            double dr = (double)b->re[k] - (double)fr[k], di = (double)b->im[k] - (double)fi[k];
            double ar = (double)fr[k], ai = (double)fi[k];
            dr = (dr < 0.0) ? -dr : dr;
            di = (di < 0.0) ? -di : di;
            ar = (ar < 0.0) ? -ar : ar;
            ai = (ai < 0.0) ? -ai : ai;
            dmax = (dr > dmax) ? dr : dmax;
            dmax = (di > dmax) ? di : dmax;
            vmax = (ar > vmax) ? ar : vmax;
            vmax = (ai > vmax) ? ai : vmax;
        }
        c->fft_rel_err = (vmax > 0.0) ? dmax / vmax : 0.0;
        free(fr);
        free(fi);
    }
    return GR_OK;
}

/* ---- output ----------------------------------------------------------------- */

static double ratio(double a, double b) { return (b > 0.0) ? a / b : 0.0; }

static double mtris(const rb *b, double sec)
{
    return (sec > 0.0) ? ((double)(b->grid.n_tris + b->cave.n_tris) / sec) * 1e-6 : 0.0;
}

static void print_table(const rb *b, const double *s, const rb_checks *c)
{
    printf("grotto bench raster: %d run%s (median), 1 and %d thread%s; %dx%d, default camera\n",
           b->runs, (b->runs == 1) ? "" : "s", b->threads, (b->threads == 1) ? "" : "s",
           RB_WIDTH, RB_HEIGHT);
    printf("meshes: water grid %dx%d (%u triangles) over x [%.1f, %.1f], z [%.1f, %.1f] m\n"
           "        + built-in cave (%u triangles) = %u triangles, %u vertices\n",
           b->grid_n, b->grid_n, (unsigned)b->grid.n_tris, (double)b->x0, (double)b->x1,
           (double)b->z0, (double)b->z1, (unsigned)b->cave.n_tris,
           (unsigned)(b->grid.n_tris + b->cave.n_tris),
           (unsigned)(b->grid.n_verts + b->cave.n_verts));
    printf("anchors: %s; %s\n\n", gl_anchor_name(), fft_anchor_name());
    printf("%-34s %9s %9s %11s %11s\n", "rasterizer (ms per frame)", "1 thr", "all thr",
           "Mtris/s 1", "Mtris/s all");
    printf("%-34s %9.3f %9.3f\n", "transform (every vertex)", s[M_XF_1] * 1e3, s[M_XF_N] * 1e3);
    printf("%-34s %9.3f %9s %11.1f\n", "raster, one band of 480 rows", s[M_FULL_1] * 1e3, "-",
           mtris(b, s[M_FULL_1]));
    printf("%-34s %9.3f %9.3f %11.1f %11.1f\n", "raster, bands of 32 rows", s[M_B32_1] * 1e3,
           s[M_B32_N] * 1e3, mtris(b, s[M_B32_1]), mtris(b, s[M_B32_N]));
    printf("%-34s %9.3f %9.3f %11.1f %11.1f\n", "frame (transform + bands of 32)",
           s[M_FRAME_1] * 1e3, s[M_FRAME_N] * 1e3, mtris(b, s[M_FRAME_1]),
           mtris(b, s[M_FRAME_N]));
    printf("%-34s %9.3f %9.3f\n", "bin (once per frame, bands of 32)", s[M_BIN] * 1e3, s[M_BIN_N] * 1e3);
    printf("%-34s %9.3f %9.3f %11.1f %11.1f\n", "raster, bands of 32, binned (+bin)",
           s[M_BB32_1] * 1e3, s[M_BB32_N] * 1e3, mtris(b, s[M_BB32_1]), mtris(b, s[M_BB32_N]));
    printf("%-34s %9.3f %9.3f %11.1f %11.1f\n", "frame (transform + bin + binned)",
           s[M_BFRAME_1] * 1e3, s[M_BFRAME_N] * 1e3, mtris(b, s[M_BFRAME_1]),
           mtris(b, s[M_BFRAME_N]));
    if (b->gl != NULL) {
        printf("%-34s %9s %9.3f %11s %11.1f\n", "llvmpipe frame (clear+draw+finish)", "-",
               s[M_GL] * 1e3, "-", mtris(b, s[M_GL]));
        printf("%-34s %9.3f %9.3f   (ours / llvmpipe, time; target <= 0.1)\n", "x llvmpipe",
               ratio(s[M_BFRAME_1], s[M_GL]), ratio(s[M_BFRAME_N], s[M_GL]));
    } else {
        printf("%-34s %s\n", "llvmpipe", gl_anchor_name());
    }
    printf("\n%-34s %9s\n", "the sea (1 thread unless said)", "ms");
    printf("%-34s %9.3f   (target <= 1.5)\n", "waves update (spectrum, 256^2 FFT)",
           s[M_WAVES] * 1e3);
    printf("%-34s %9.3f\n", "grid build (256x256)", s[M_GRID] * 1e3);
    printf("%-34s %9.3f   (%d thread%s: vertices only, as grotto render)\n",
           "grid vertices, all threads", s[M_GRID_N] * 1e3, b->threads, (b->threads == 1) ? "" : "s");
    printf("\n%-34s %9s %9s %9s\n", "FFT 256x256 complex, forward", "ours us", "FFTW us",
           "x FFTW");
    if (b->fftw != NULL) {
        printf("%-34s %9.1f %9.1f %9.2f   (ours / FFTW, time; target <= 2)\n", "gr_fft_2d",
               s[M_FFT] * 1e6, s[M_FFTW] * 1e6, ratio(s[M_FFT], s[M_FFTW]));
    } else {
        printf("%-34s %9.1f %9s %9s   %s\n", "gr_fft_2d", s[M_FFT] * 1e6, "-", "-",
               fft_anchor_name());
    }
    printf("\nchecks: covered pixels ours %ld", c->covered);
    if (c->gl_covered >= 0) {
        printf(", llvmpipe %ld", c->gl_covered);
    }
    printf("; bands of 32 (binned or not, bins on 1 or all threads) = one band of 480: %s",
           c->bands_match ? "yes" : "NO (a bug)");
    if (c->fft_rel_err >= 0.0) {
        printf("; FFT max |ours - FFTW| / max |FFTW| = %.2g (FFTW plan %.0f ms)",
               c->fft_rel_err, b->fftw_plan_ms);
    }
    printf("\n");
}

static void print_json(const rb *b, const double *s, const rb_checks *c)
{
    printf("{\"bench\": \"raster\", \"version\": \"%s\", \"runs\": %d, \"threads\": %d, "
           "\"openmp\": %s, \"view\": [%d, %d], \"band_rows\": %d, ",
           GR_VERSION_STRING, b->runs, b->threads, GR_OPENMP ? "true" : "false", RB_WIDTH,
           RB_HEIGHT, RB_BAND);
    printf("\"grid\": %d, \"grid_extent\": [%.6g, %.6g, %.6g, %.6g], \"grid_triangles\": %u, "
           "\"cave_triangles\": %u, \"triangles\": %u, \"vertices\": %u, ",
           b->grid_n, (double)b->x0, (double)b->z0, (double)b->x1, (double)b->z1,
           (unsigned)b->grid.n_tris, (unsigned)b->cave.n_tris,
           (unsigned)(b->grid.n_tris + b->cave.n_tris),
           (unsigned)(b->grid.n_verts + b->cave.n_verts));
    if (b->gl != NULL) {
        printf("\"llvmpipe\": \"%s\", ", gl_anchor_name());
    } else {
        printf("\"llvmpipe\": null, ");
    }
    if (b->fftw != NULL) {
        printf("\"fftw\": \"%s\", ", fft_anchor_name());
    } else {
        printf("\"fftw\": null, ");
    }
    bench_json_num("transform_ms_1", s[M_XF_1] * 1e3, 0);
    bench_json_num("transform_ms_all", s[M_XF_N] * 1e3, 0);
    bench_json_num("raster_full_ms_1", s[M_FULL_1] * 1e3, 0);
    bench_json_num("raster_band_ms_1", s[M_B32_1] * 1e3, 0);
    bench_json_num("raster_band_ms_all", s[M_B32_N] * 1e3, 0);
    bench_json_num("frame_ms_1", s[M_FRAME_1] * 1e3, 0);
    bench_json_num("frame_ms_all", s[M_FRAME_N] * 1e3, 0);
    bench_json_num("bin_ms", s[M_BIN] * 1e3, 0);
    bench_json_num("bin_ms_all", s[M_BIN_N] * 1e3, 0);
    bench_json_num("raster_binned_ms_1", s[M_BB32_1] * 1e3, 0);
    bench_json_num("raster_binned_ms_all", s[M_BB32_N] * 1e3, 0);
    bench_json_num("frame_binned_ms_1", s[M_BFRAME_1] * 1e3, 0);
    bench_json_num("frame_binned_ms_all", s[M_BFRAME_N] * 1e3, 0);
    bench_json_num("mtris_1", mtris(b, s[M_FRAME_1]), 0);
    bench_json_num("mtris_all", mtris(b, s[M_FRAME_N]), 0);
    if (b->gl != NULL) {
        bench_json_num("llvmpipe_ms", s[M_GL] * 1e3, 0);
        /* Against the binned frame: the one `grotto render` draws. */
        bench_json_num("ratio_llvmpipe_1", ratio(s[M_BFRAME_1], s[M_GL]), 0);
        bench_json_num("ratio_llvmpipe_all", ratio(s[M_BFRAME_N], s[M_GL]), 0);
        printf("\"llvmpipe_covered\": %ld, ", c->gl_covered);
    } else {
        printf("\"llvmpipe_ms\": null, \"ratio_llvmpipe_1\": null, \"ratio_llvmpipe_all\": null, "
               "\"llvmpipe_covered\": null, ");
    }
    bench_json_num("waves_update_ms", s[M_WAVES] * 1e3, 0);
    bench_json_num("grid_build_ms", s[M_GRID] * 1e3, 0);
    bench_json_num("grid_vertices_ms_all", s[M_GRID_N] * 1e3, 0);
    bench_json_num("fft_us", s[M_FFT] * 1e6, 0);
    if (b->fftw != NULL) {
        bench_json_num("fftw_us", s[M_FFTW] * 1e6, 0);
        bench_json_num("ratio_fftw", ratio(s[M_FFT], s[M_FFTW]), 0);
        bench_json_num("fftw_plan_ms", b->fftw_plan_ms, 0);
        bench_json_num("fft_rel_err", c->fft_rel_err, 0);
    } else {
        printf("\"fftw_us\": null, \"ratio_fftw\": null, \"fftw_plan_ms\": null, "
               "\"fft_rel_err\": null, ");
    }
    printf("\"covered\": %ld, \"bands_match\": %s}\n", c->covered,
           c->bands_match ? "true" : "false");
}

/* ---- the command -------------------------------------------------------------- */

int cli_bench_raster(int argc, char **argv)
{
    rb b;
    rb_checks c;
    double sec[M_COUNT];
    int i, json = 0, quick = 0, runs = 5, threads = 0, runs_given = 0, code = 0;
    gr_error err;
    gr_status st;

    memset(&b, 0, sizeof b);
    memset(&c, 0, sizeof c);
    gr_error_clear(&err);
    for (i = 2; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            cli_help_bench_raster();
            return 0;
        }
        if (strcmp(a, "--json") == 0) {
            json = 1;
        } else if (strcmp(a, "--quick") == 0) {
            quick = 1;
        } else if (strcmp(a, "--runs") == 0 || strcmp(a, "--threads") == 0) {
            if (i + 1 >= argc) {
                return cli_usage("%s needs a value", a);
            }
            if (a[2] == 'r') {
                if (!cli_parse_int(argv[i + 1], 1, RB_MAX_RUNS, &runs)) {
                    return cli_usage("--runs '%s': expected 1..1000", argv[i + 1]);
                }
                runs_given = 1;
            } else if (!cli_parse_int(argv[i + 1], 0, 256, &threads)) {
                return cli_usage("--threads '%s': expected 0..256 (0 = all cores)", argv[i + 1]);
            }
            i++;
        } else {
            return cli_usage("unknown argument '%s' for bench raster", a);
        }
    }
    b.runs = (quick && !runs_given) ? 1 : runs;
    b.fft_reps = quick ? RB_FFT_REPS_QUICK : RB_FFT_REPS;
#if GR_OPENMP
    b.threads = (threads > 0) ? threads : omp_get_max_threads();
#else
    (void)threads;
    b.threads = 1;
#endif

    st = setup(&b, quick, &err);
    if (st == GR_OK) {
        st = check(&b, &c, &err);
    }
    if (st != GR_OK) {
        free_rb(&b);
        return cli_fail(st, err.msg);
    }
    measure_all(&b, sec);
    if (json) {
        print_json(&b, sec, &c);
    } else {
        print_table(&b, sec, &c);
    }
    if (!c.bands_match) {
        fprintf(stderr, "grotto: bench raster: bands of %d rows differ from one band of %d "
                        "(a bug)\n",
                RB_BAND, RB_HEIGHT);
        code = EXIT_RUNTIME;
    }
    free_rb(&b);
    if (fflush(stdout) != 0) {
        code = EXIT_RUNTIME;
    }
    return code;
}
