/*
 * bench.c - `grotto bench bvh`: how fast the BVH answers the queries
 * grotto asks (issue 3, item 5; docs/bench.md says how to read it).
 *
 * For each mesh (the built-in cave, the rough-rock cave, an OBJ if given):
 * the BVH build time (median of --runs, one thread) and its bytes per
 * triangle, then M rays/s, on one thread and on all, for three ray sets:
 *   (a) reflection rays: one per water pixel of the default view (the
 *       camera ray meets y = 0 before the cave), mirrored about a wavy
 *       normal (wave_normal), from the water point; any-hit and closest;
 *   (b) the precompute's refracted rays: for every grid point under the
 *       surface (32 x 32 x 8 volume points, 32 x 32 floor points) and each
 *       of --rays directions w over the upper hemisphere (Hammersley), the
 *       water segment from the point up to y = 0 along the refracted
 *       direction (Snell, ior 1.34, gr_refract), then the air segment from
 *       that surface point along w; any-hit, one gr_bvh_occluded per
 *       segment;
 *   (c) the same rays as (b) in the precompute's batch shape: one
 *       gr_bvh_occluded_dir call per direction and segment over all grid
 *       points.
 * (a) is small, so each of its timed runs passes over it until it has
 * answered A_MIN_RAYS rays.
 * In the same run and on the same rays: the exhaustive loop on a
 * subsample (ratio BVH / exhaustive) and, when the CLI was built with
 * Embree (bench/anchor.h), Embree 3's rtcOccluded1 / rtcIntersect1 (ratio
 * ours / Embree). Hit counts are compared engine against engine; the BVH
 * must agree with the exhaustive loop exactly (a mismatch is a bug and
 * makes the command exit 1), Embree may differ on a few rays that graze
 * an edge (reported). On (a) the closest hit is also timed against our
 * own any-hit, run by run (closest hit / any-hit, issue 3's target);
 * with --closest-b, on (b)'s water and air segments too (rays that mostly
 * miss, and rays that nearly all end on the rock: the ratio's two ends).
 *
 * A benchmark, not a test: it reports numbers and never fails on them.
 * Times are medians of --runs runs from cli_now (CLOCK_MONOTONIC); the
 * ratios to Embree and the thread scaling are medians of run-by-run
 * ratios (see measure).
 *
 * `grotto bench raster` lives in bench_raster.c; cli_bench hands it over.
 */
#include "bench_int.h"
#include "cli.h"
#include "grotto/optics.h"
#include "grotto/raster.h"

#include "../../bench/anchor.h"

#include <float.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if GR_OPENMP
#include <omp.h>
#endif

void cli_help_bench(void)
{
    printf("usage: grotto bench bvh [MESH.obj] [--json] [--runs N] [--threads N] [--rays M]\n"
           "                        [--cave builtin|rough|all] [--leaf N] [--bins N] [--quick]\n"
           "                        [--closest-b]\n"
           "\n"
           "Benchmarks the BVH on the built-in cave, the rough-rock cave (about 130 k\n"
           "triangles) and MESH.obj if given: build time, bytes per triangle, and M rays/s\n"
           "on one thread and on all threads for (a) reflection rays of the default view\n"
           "(wavy normals; any-hit and closest hit), (b) the precompute's refracted rays\n"
           "(water segment, then air segment) and (c) the same rays as direction batches.\n"
           "Compares, on the same rays, with the exhaustive loop (a subsample) and with\n"
           "Embree 3 when built with it (libembree-dev). See docs/bench.md.\n"
           "\n"
           "  --json          one JSON object on stdout instead of the table\n"
           "  --runs N        timed runs per measurement, the median is reported (default 5)\n"
           "  --threads N     threads for the all-threads runs (default: all cores)\n"
           "  --rays M        directions per grid point for (b) and (c) (default 256)\n"
           "  --cave C        which built-in cave: builtin, rough or all (default all)\n"
           "  --leaf N        the BVH's max_leaf_tris, 1..16 (default 6; for tuning)\n"
           "  --bins N        the BVH's SAH bins per axis, 4..64 (default 16; for tuning)\n"
           "  --quick         a small smoke run: 160x120 view, 8 directions, 1 run\n"
           "  --closest-b     also time the closest hit on (b)'s water and air segments,\n"
           "                  each against our any-hit on the same rays (about 40%%\n"
           "                  more time)\n"
           "\n");
    cli_help_bench_raster();
    printf("\n");
    cli_help_bench_transport();
    printf("\n");
    cli_help_bench_paper();
    printf("\n");
    cli_help_bench_pareto();
    printf("\n");
    cli_help_bench_glow();
}

/* ---- settings --------------------------------------------------------- */

typedef struct bench_opts {
    const char *mesh_path; /* NULL: only the two built-in caves */
    int json;
    int runs;    /* >= 1 */
    int threads; /* 0: all */
    int dirs;    /* directions per grid point */
    int quick;
    int closest_b;     /* --closest-b: closest hit / any-hit on (b)'s segments too */
    int width, height; /* the view for (a) */
    int caves;         /* bit 0: the built-in cave, bit 1: the rough one */
    gr_bvh_config cfg; /* the BVH's build settings (--leaf, --bins) */
} bench_opts;

/* The precompute grid (scene defaults: 32 x 32 floor points, 32 x 32 x 8
 * volume points, floor at y = -16). */
#define GRID_X 32
#define GRID_Z 32
#define GRID_LEVELS 8
#define FLOOR_Y (-16.0f)
#define WATER_IOR 1.34f
/* Work the exhaustive loop may take per measurement, in ray-triangle
 * tests: its subsample is this divided by the mesh's triangles. */
#define EXHAUSTIVE_BUDGET 1.5e8
#define EXHAUSTIVE_BUDGET_QUICK 4e6
#define A_MIN_RAYS 1000000L /* rays a timed run of (a) answers at least (bench_mesh) */

/* ---- engines: one signature for every ray engine ------------------------ */

typedef int (*occ_fn)(const void *eng, const gr_ray *r);
typedef int (*hit_fn)(const void *eng, const gr_ray *r, gr_hit *h);

static int bvh_occ(const void *e, const gr_ray *r) { return gr_bvh_occluded((const gr_bvh *)e, r); }
static int bvh_hit(const void *e, const gr_ray *r, gr_hit *h)
{
    return gr_bvh_intersect((const gr_bvh *)e, r, h);
}
/* The closest hit with an any-hit's signature (hit or miss), for
 * --closest-b: the whole query runs, its hit is dropped. */
static int bvh_closest_occ(const void *e, const gr_ray *r)
{
    gr_hit h;
    return gr_bvh_intersect((const gr_bvh *)e, r, &h);
}
static int mesh_occ(const void *e, const gr_ray *r) { return gr_mesh_occluded((const gr_mesh *)e, r); }
static int mesh_hit(const void *e, const gr_ray *r, gr_hit *h)
{
    return gr_mesh_intersect((const gr_mesh *)e, r, h);
}
static int emb_occ(const void *e, const gr_ray *r) { return anchor_occluded((const anchor *)e, r); }
static int emb_hit(const void *e, const gr_ray *r, gr_hit *h)
{
    return anchor_intersect((const anchor *)e, r, h);
}

/* ---- the ray sets ----------------------------------------------------- */

/* The wavy water surface for (a): h(x, z) = sum of four sines,
 * a_i sin(kx_i x + kz_i z + p_i), wavelengths 7, 3.1, 1.3 and 0.6 m in
 * four directions, slopes a_i k_i of about 0.045 each (a moderate sea);
 * the normal is (-dh/dx, 1, -dh/dz), made unit. A stand-in until the wave
 * models of a later issue. */
static gr_vec3 wave_normal(gr_real x, gr_real z)
{
    static const float amp[4] = {0.05f, 0.023f, 0.0095f, 0.0043f};
    static const float kx[4] = {0.8976f, -1.4330f, 2.4168f, -5.2360f};
    static const float kz[4] = {0.0f, 1.4330f, 4.1860f, -9.0690f};
    static const float ph[4] = {0.0f, 1.3f, 2.9f, 4.4f};
    gr_real hx = 0.0f, hz = 0.0f;
    int i;
    for (i = 0; i < 4; i++) {
        gr_real c = amp[i] * gr_cosf((kx[i] * x) + (kz[i] * z) + ph[i]);
        hx += c * kx[i];
        hz += c * kz[i];
    }
    return gr_v3_normalize(gr_v3(-hx, 1.0f, -hz));
}

/* (b)'s rays are generated, not stored: ray (p, j, seg) of the flat index
 * ((p * M) + j) * 2 + seg, seg 0 the water segment, 1 the air segment.
 * Every engine builds them with these two functions, so they get the same
 * bits. */
typedef struct bset {
    gr_vec3 *pts;  /* grid points, y < 0 */
    uint32_t n_pts;
    gr_vec3 *wdir; /* per direction: up along the refracted ray (unit) */
    gr_vec3 *adir; /* per direction: the air direction (unit, up) */
    uint32_t n_dirs;
} bset;

/* The water segment's length from o (y < 0) along w (w.y > 0) to y = 0. */
static GR_INLINE gr_real water_len(gr_vec3 o, gr_vec3 w) { return -o.y / w.y; }

static GR_INLINE gr_vec3 surface_point(gr_vec3 o, gr_vec3 w, gr_real s)
{
    gr_vec3 p = gr_v3_madd(o, w, s);
    p.y = 0.0f; /* on the surface exactly */
    return p;
}

static GR_INLINE gr_ray b_ray(const bset *b, uint32_t p, uint32_t j, int seg)
{
    gr_ray r;
    gr_vec3 o = b->pts[p], w = b->wdir[j];
    gr_real s = water_len(o, w);
    r.tmin = 0.0f;
    if (seg == 0) {
        r.org = o;
        r.dir = w;
        r.tmax = s;
    } else {
        r.org = surface_point(o, w, s);
        r.dir = b->adir[j];
        r.tmax = FLT_MAX;
    }
    return r;
}

/* The radical inverse in base 2 (van der Corput), for Hammersley points. */
static gr_real radical_inverse(uint32_t i)
{
    i = (i << 16) | (i >> 16);
    i = ((i & 0x55555555u) << 1) | ((i & 0xaaaaaaaau) >> 1);
    i = ((i & 0x33333333u) << 2) | ((i & 0xccccccccu) >> 2);
    i = ((i & 0x0f0f0f0fu) << 4) | ((i & 0xf0f0f0f0u) >> 4);
    i = ((i & 0x00ff00ffu) << 8) | ((i & 0xff00ff00u) >> 8);
    return (gr_real)((double)i * (1.0 / 4294967296.0));
}

/* The grid over the footprint [x0, x1] x [z0, z1]: volume points at
 * depths 1, 3, ..., 15 m, then the floor points at y = -16; and n_dirs
 * Hammersley directions uniform over the upper hemisphere (cos theta =
 * (j + 0.5) / n, never horizontal) with their refracted twins. */
static int make_bset(bset *b, gr_real x0, gr_real x1, gr_real z0, gr_real z1, uint32_t n_dirs)
{
    uint32_t i, k, l, n = 0, j;
    b->n_pts = (GRID_X * GRID_Z * GRID_LEVELS) + (GRID_X * GRID_Z);
    b->n_dirs = n_dirs;
    b->pts = (gr_vec3 *)malloc(sizeof(gr_vec3) * b->n_pts);
    b->wdir = (gr_vec3 *)malloc(sizeof(gr_vec3) * n_dirs);
    b->adir = (gr_vec3 *)malloc(sizeof(gr_vec3) * n_dirs);
    if (b->pts == NULL || b->wdir == NULL || b->adir == NULL) {
        return 0;
    }
    for (l = 0; l <= GRID_LEVELS; l++) {
        gr_real y = (l == GRID_LEVELS) ? FLOOR_Y
                                       : (FLOOR_Y * (((gr_real)l + 0.5f) / (gr_real)GRID_LEVELS));
        for (k = 0; k < GRID_Z; k++) {
            for (i = 0; i < GRID_X; i++) {
                gr_real fx = ((gr_real)i + 0.5f) / (gr_real)GRID_X;
                gr_real fz = ((gr_real)k + 0.5f) / (gr_real)GRID_Z;
                b->pts[n++] = gr_v3(x0 + ((x1 - x0) * fx), y, z0 + ((z1 - z0) * fz));
            }
        }
    }
    for (j = 0; j < n_dirs; j++) {
        gr_real c = ((gr_real)j + 0.5f) / (gr_real)n_dirs;
        gr_real s = gr_sqrtf(gr_maxr(0.0f, 1.0f - (c * c)));
        gr_real phi = 2.0f * GR_PIF * radical_inverse(j);
        gr_vec3 w = gr_v3(s * gr_cosf(phi), c, s * gr_sinf(phi));
        gr_vec3 t = gr_v3(0.0f, -1.0f, 0.0f);
        /* Light from w crosses the surface going down (-w); the path back
         * up from a point under water runs along -t. Air to water never
         * reflects totally, so gr_refract always succeeds here. */
        gr_refract(gr_v3_scale(w, -1.0f), gr_v3(0.0f, 1.0f, 0.0f), WATER_IOR, &t);
        b->adir[j] = w;
        b->wdir[j] = gr_v3_scale(t, -1.0f);
    }
    return 1;
}

static void free_bset(bset *b)
{
    free(b->pts);
    free(b->wdir);
    free(b->adir);
    memset(b, 0, sizeof *b);
}

/* (a): one ray per water pixel of the default view over a w x h image,
 * classified with the BVH (not timed). Returns the count, or -1 when out
 * of memory. */
static long make_aset(const gr_bvh *bvh, int w, int h, gr_ray **out)
{
    gr_scene s;
    gr_camera cam;
    gr_ray *rays = (gr_ray *)malloc(sizeof(gr_ray) * (size_t)w * (size_t)h);
    long n = 0;
    int i, j;
    gr_scene_default(&s);
    *out = rays;
    if (rays == NULL || gr_camera_init(&cam, &s.camera, w, h, NULL) != GR_OK) {
        return -1;
    }
    for (j = 0; j < h; j++) {
        for (i = 0; i < w; i++) {
            gr_ray r = gr_camera_ray(&cam, (gr_real)i + 0.5f, (gr_real)j + 0.5f);
            gr_vec3 p, d, nrm;
            if (!(r.dir.y < 0.0f)) {
                continue;
            }
            r.tmax = -r.org.y / r.dir.y;
            if (gr_bvh_occluded(bvh, &r)) {
                continue; /* the cave is in front of the water */
            }
            p = gr_v3_madd(r.org, r.dir, r.tmax);
            p.y = 0.0f;
            nrm = wave_normal(p.x, p.z);
            d = gr_reflect(r.dir, nrm);
            if (!(d.y > 0.0f)) {
                /* Grazing view over a steep wave: the mirror would point
                 * into the water; use the still surface instead. */
                d = gr_reflect(r.dir, gr_v3(0.0f, 1.0f, 0.0f));
            }
            rays[n].org = p;
            rays[n].dir = d;
            rays[n].tmin = 0.0f;
            rays[n].tmax = FLT_MAX;
            n++;
        }
    }
    return n;
}

/* ---- timing ------------------------------------------------------------- */

/* Any-hit over stored rays; out[i] = result; returns the hit count. */
static long run_stored(occ_fn fn, const void *eng, const gr_ray *rays, long n, uint8_t *out,
                       int nthr)
{
    long i, hits = 0;
    (void)nthr;
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 256) num_threads(nthr) reduction(+ : hits)
#endif
    for (i = 0; i < n; i++) {
        int o = fn(eng, &rays[i]);
        out[i] = (uint8_t)o;
        hits += o;
    }
    return hits;
}

/* Closest hit over stored rays; prim[i] = the triangle (UINT32_MAX on a
 * miss), t[i] = the distance. Returns the hit count. */
static long run_closest(hit_fn fn, const void *eng, const gr_ray *rays, long n, uint32_t *prim,
                        gr_real *t, int nthr)
{
    long i, hits = 0;
    (void)nthr;
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 256) num_threads(nthr) reduction(+ : hits)
#endif
    for (i = 0; i < n; i++) {
        gr_hit h;
        int o = fn(eng, &rays[i], &h);
        prim[i] = o ? h.prim : UINT32_MAX;
        t[i] = o ? h.t : 0.0f;
        hits += o;
    }
    return hits;
}

/* (b) with single rays: the segments first .. last of each path (0 the
 * water segment, 1 the air segment; 0 .. 1 is (b) itself, one kind alone
 * the water or air rows); out[] by (b)'s flat index (entries of a kind
 * not run are left as they are). */
static long run_b(occ_fn fn, const void *eng, const bset *b, int first, int last, uint8_t *out,
                  int nthr)
{
    long p, hits = 0;
    uint32_t m = b->n_dirs;
    (void)nthr;
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 4) num_threads(nthr) reduction(+ : hits)
#endif
    for (p = 0; p < (long)b->n_pts; p++) {
        uint32_t j;
        for (j = 0; j < m; j++) {
            size_t f = (((size_t)p * m) + j) * 2u;
            int seg;
            for (seg = first; seg <= last; seg++) {
                gr_ray r = b_ray(b, (uint32_t)p, j, seg);
                int o = fn(eng, &r);
                out[f + (size_t)seg] = (uint8_t)o;
                hits += o;
            }
        }
    }
    return hits;
}

/* Per-thread buffers of (c). */
typedef struct cbuf {
    gr_vec3 *orgs;
    gr_real *tmax;
} cbuf;

/* (c): per direction, one gr_bvh_occluded_dir over every grid point's
 * water segment, then one over their air segments; out[] direction by
 * direction, ((j * 2) + seg) * n_pts + p (c_mismatches compares it with
 * (b)'s flat index). Not in (b)'s order: there the directions j and j + 1
 * that two threads take at once land in the same cache line, and that
 * false sharing held (c) to 1.55x on 2 threads (portable, built-in cave). */
static long run_c(const gr_bvh *bvh, const bset *b, cbuf *bufs, uint8_t *out, int nthr)
{
    long j, hits = 0;
    uint32_t m = b->n_dirs, np = b->n_pts;
    (void)nthr;
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthr) reduction(+ : hits)
#endif
    for (j = 0; j < (long)m; j++) {
        int me = 0;
        cbuf *cb;
        uint32_t p;
        gr_vec3 w = b->wdir[j];
#if GR_OPENMP
        me = omp_get_thread_num();
#endif
        cb = &bufs[me];
        for (p = 0; p < np; p++) {
            cb->tmax[p] = water_len(b->pts[p], w);
        }
        uint8_t *ow = out + ((size_t)j * 2u * np), *oa = ow + np;
        gr_bvh_occluded_dir(bvh, w, b->pts, 0.0f, cb->tmax, np, ow);
        for (p = 0; p < np; p++) {
            hits += ow[p];
            cb->orgs[p] = surface_point(b->pts[p], w, cb->tmax[p]);
            cb->tmax[p] = FLT_MAX;
        }
        gr_bvh_occluded_dir(bvh, b->adir[j], cb->orgs, 0.0f, cb->tmax, np, oa);
        for (p = 0; p < np; p++) {
            hits += oa[p];
        }
    }
    return hits;
}

/* The rays whose answer in (c) (out_c, run_c's order) differs from (b)'s
 * (out_b, (b)'s flat index). */
static long c_mismatches(const bset *b, const uint8_t *out_c, const uint8_t *out_b)
{
    uint32_t p, j, m = b->n_dirs, np = b->n_pts;
    long mis = 0;
    for (j = 0; j < m; j++) {
        const uint8_t *ow = out_c + ((size_t)j * 2u * np), *oa = ow + np;
        for (p = 0; p < np; p++) {
            size_t f = (((size_t)p * m) + j) * 2u;
            mis += (ow[p] != out_b[f]) + (oa[p] != out_b[f + 1u]);
        }
    }
    return mis;
}

/* ---- one measurement ------------------------------------------------------ */

/* One engine on one ray set: median M rays/s at 1 and at all threads, and
 * the hits. mrays_all is 0 when it was not measured. scale: all threads
 * over one, the median of the run-by-run ratios (1 when all threads is
 * one). For every job but the first of a measurement, x0_1 and x0_all:
 * the first job's rate over this one's, the median of the run-by-run
 * ratios (0 when not measured). */
typedef struct meas {
    double mrays_1, mrays_all, scale;
    double x0_1, x0_all;
    long hits, rays;
} meas;

/* Which loop a measurement runs. */
typedef enum kind { K_STORED, K_CLOSEST, K_B, K_BSEG, K_C, K_SUB_OCC, K_SUB_HIT } kind;

typedef struct job {
    kind k;
    occ_fn occ;
    hit_fn hit;
    const void *eng;
    const gr_ray *rays; /* stored sets and subsamples */
    long n;
    const bset *b;
    int seg; /* K_BSEG: 0 water segments, 1 air segments */
    cbuf *bufs;
    uint8_t *out;
    uint32_t *prim;
    gr_real *t;
    int reps; /* K_STORED, K_CLOSEST: passes over the rays per run (0: one) */
} job;

/* A job over (b)'s rays (K_B: both segments; K_BSEG: segment seg). */
static job b_job(kind k, occ_fn occ, const void *eng, const bset *b, int seg, uint8_t *out)
{
    job jb;
    memset(&jb, 0, sizeof jb);
    jb.k = k;
    jb.occ = occ;
    jb.eng = eng;
    jb.b = b;
    jb.seg = seg;
    jb.out = out;
    return jb;
}

/* A job's passes over its rays per run (reps, where 0 means one). */
static int job_passes(const job *jb) { return (jb->reps > 1) ? jb->reps : 1; }

static long run_job(const job *jb, int nthr)
{
    switch (jb->k) {
    case K_STORED:
    case K_SUB_OCC:
    case K_CLOSEST:
    case K_SUB_HIT: {
        /* Every pass answers the same rays the same way: the hits of one. */
        long hits = 0;
        int k, passes = job_passes(jb);
        for (k = 0; k < passes; k++) {
            hits = (jb->k == K_STORED || jb->k == K_SUB_OCC)
                       ? run_stored(jb->occ, jb->eng, jb->rays, jb->n, jb->out, nthr)
                       : run_closest(jb->hit, jb->eng, jb->rays, jb->n, jb->prim, jb->t, nthr);
        }
        return hits;
    }
    case K_B:
        return run_b(jb->occ, jb->eng, jb->b, 0, 1, jb->out, nthr);
    case K_BSEG:
        return run_b(jb->occ, jb->eng, jb->b, jb->seg, jb->seg, jb->out, nthr);
    case K_C:
        return run_c((const gr_bvh *)jb->eng, jb->b, jb->bufs, jb->out, nthr);
    }
    return 0;
}

/* Times up to MAX_JOBS jobs (engines, or one engine's two queries) on one
 * ray set, interleaved: each run times every job once on one thread and
 * then (when threads[i] > 1) once on threads[i] threads, one after the
 * other, so that a change in the machine's load during the measurement
 * hits all of them alike. jobs[i] runs runs[i] times, after one untimed
 * warm-up run at each thread count; each rate is the median. The ratios are medians of run-by-run ratios:
 * each pair of runs is timed back to back, so a change of the machine's
 * load from one run to the next (this VM has slow phases of about a
 * minute) cancels out of their ratio, which it does not from the ratio of
 * two medians. */
#define MAX_JOBS 4
#define MAX_RUNS 1000

/* Wakes the OpenMP team before a timed run on nthr threads. The runs on
 * one thread between them leave the other threads idle long enough to
 * sleep, and waking a sleeping thread (on this VM, a descheduled virtual
 * CPU) took a millisecond or more: (a)'s runs on 2 threads take about
 * 5 ms, and their scaling read 1.44 instead of 1.8-1.9. An application
 * keeps its team busy; so does the timed run, once the team is up. */
static void wake_team(int nthr)
{
    (void)nthr;
#if GR_OPENMP
    /* An empty region still starts (and joins) every thread of the team. */
#pragma omp parallel num_threads(nthr)
    {
    }
#endif
}

/* The median over r < n of (a[r] ka) / (b[r] kb), a run-by-run ratio (0
 * for a run whose denominator is 0, and 0 when n is 0); q: room for n. */
static double paired_median(const double *a, double ka, const double *b, double kb, int n,
                            double *q)
{
    int r;
    for (r = 0; r < n; r++) {
        double d = b[r] * kb;
        q[r] = (d > 0.0) ? (a[r] * ka) / d : 0.0;
    }
    return (n > 0) ? bench_median(q, n) : 0.0;
}

static void measure(const job *jobs, int n_jobs, const long *n_rays, const int *runs,
                    const int *threads, meas *m)
{
    static double dt[MAX_JOBS][2][MAX_RUNS]; /* [job][0: one thread, 1: threads[i]][run] */
    double q[MAX_RUNS], work[MAX_JOBS]; /* work: rays answered per run */
    int r, pass, i, max_runs = 0;
    for (i = 0; i < n_jobs; i++) {
        memset(&m[i], 0, sizeof m[i]);
        m[i].rays = n_rays[i];
        work[i] = (double)n_rays[i] * (double)job_passes(&jobs[i]);
        max_runs = (runs[i] > max_runs) ? runs[i] : max_runs;
    }
    /* One untimed warm-up run each: caches, page faults, and the OpenMP
     * team's start-up stay out of the medians. */
    for (i = 0; i < n_jobs; i++) {
        (void)run_job(&jobs[i], 1);
        if (threads[i] > 1) {
            (void)run_job(&jobs[i], threads[i]);
        }
    }
    for (r = 0; r < max_runs; r++) {
        for (i = 0; i < n_jobs; i++) {
            for (pass = 0; pass < 2; pass++) {
                double t0;
                if (r >= runs[i] || (pass == 1 && threads[i] <= 1)) {
                    continue;
                }
                if (pass == 1) {
                    wake_team(threads[i]);
                }
                t0 = cli_now();
                m[i].hits = run_job(&jobs[i], (pass == 0) ? 1 : threads[i]);
                dt[i][pass][r] = cli_now() - t0;
            }
        }
    }
    for (pass = 0; pass < 2; pass++) {
        /* The first job against each other one, run by run. Before the
         * medians below, which sort dt. */
        for (i = 1; i < n_jobs; i++) {
            int nq = (runs[i] < runs[0]) ? runs[i] : runs[0];
            double x;
            if (pass == 1 && (threads[i] <= 1 || threads[0] <= 1)) {
                m[i].x0_all = (threads[i] <= 1 && threads[0] <= 1) ? m[i].x0_1 : 0.0;
                continue;
            }
            x = paired_median(dt[i][pass], work[0], dt[0][pass], work[i], nq, q);
            if (pass == 0) {
                m[i].x0_1 = x;
            } else {
                m[i].x0_all = x;
            }
        }
    }
    for (i = 0; i < n_jobs; i++) {
        double med;
        /* The thread scaling, run by run: one thread's time over the
         * same run's time on threads[i]. */
        if (threads[i] > 1) {
            m[i].scale = paired_median(dt[i][0], 1.0, dt[i][1], 1.0, runs[i], q);
        }
        for (pass = 0; pass < 2; pass++) {
            double rate;
            if (pass == 1 && threads[i] <= 1) {
                m[i].mrays_all = m[i].mrays_1; /* all threads is one thread */
                m[i].scale = 1.0;
                continue;
            }
            med = bench_median(dt[i][pass], runs[i]);
            rate = (med > 0.0) ? (work[i] / med) * 1e-6 : 0.0;
            if (pass == 0) {
                m[i].mrays_1 = rate;
            } else {
                m[i].mrays_all = rate;
            }
        }
    }
}

/* ---- per mesh -------------------------------------------------------------- */

/* Times jobs[0 .. n_jobs) (at most 2) on n_seg of (b)'s segments of one
 * kind, each runs times, on one thread and on all. */
static void measure_segs(const job *jobs, int n_jobs, long n_seg, int runs, int all, meas *m)
{
    long nr[2];
    int rn[2], th[2];
    nr[0] = nr[1] = n_seg;
    rn[0] = rn[1] = runs;
    th[0] = th[1] = all;
    measure(jobs, n_jobs, nr, rn, th, m);
}

/* One ray set's numbers for the report. */
typedef struct set_report {
    const char *name;  /* JSON key */
    const char *label; /* table label */
    meas bvh, exh, emb;
    long exh_rays;      /* subsample size */
    long exh_mismatch;  /* BVH vs exhaustive on the subsample: must be 0 */
    long emb_mismatch;  /* BVH vs Embree, all rays (closest: hit/miss or triangle) */
    int has_emb;
} set_report;

/* Fills s from an any-hit measurement m (BVH, exhaustive subsample, Embree)
 * and counts the rays whose answers differ: the exhaustive loop answered
 * every stride-th of the n rays (n_sub of them), Embree all n (when
 * has_emb). */
static void record_anyhit(set_report *s, const meas *m, const uint8_t *out_bvh,
                          const uint8_t *out_exh, long stride, long n_sub,
                          const uint8_t *out_emb, long n, int has_emb)
{
    long i = 0, mis = 0;
    s->bvh = m[0];
    s->exh = m[1];
    for (i = 0; i < n_sub; i++) {
        mis += out_exh[i] != out_bvh[i * stride];
    }
    s->exh_rays = n_sub;
    s->exh_mismatch = mis;
    if (has_emb) {
        for (mis = 0, i = 0; i < n; i++) {
            mis += out_emb[i] != out_bvh[i];
        }
        s->emb = m[2];
        s->has_emb = 1;
        s->emb_mismatch = mis;
    }
}


/* The ray sets in the report's order: (a) any-hit and closest, (b), (b)'s
 * water and air segments alone, (c). */
enum { SET_A_ANY, SET_A_CLOSEST, SET_B, SET_B_WATER, SET_B_AIR, SET_C, N_SETS };

typedef struct mesh_report {
    char name[64];
    uint32_t n_tris;
    double build_ms, bytes_per_tri;
    gr_bvh_stats st;
    int has_emb;
    double emb_build_ms, emb_bytes_per_tri;
    set_report sets[N_SETS];
    /* (a): closest hit's rate over any-hit's, medians of run-by-run
     * ratios (1 thread, all threads), and the rays where the two disagree
     * on hit or miss (must be 0). */
    double closest_over_any_1, closest_over_any_all;
    long closest_any_mismatch;
    /* --closest-b: the same ratio on (b)'s water [0] and air [1]
     * segments, [seg][0] one thread, [seg][1] all; and the segments
     * where the two disagree on hit or miss (must be 0). */
    double closest_over_any_b[2][2];
    long closest_any_b_mismatch;
    int a_reps; /* passes over (a)'s rays per timed run */
} mesh_report;

/* Every sub-th index of 0 .. n-1, at most n_sub of them. */
static long pick_stride(long n, double budget, uint32_t n_tris)
{
    long want = (long)(budget / (double)(n_tris > 0 ? n_tris : 1u));
    if (want < 64) {
        want = 64;
    }
    return (n <= want) ? 1 : ((n + want - 1) / want);
}

/* Builds the BVH runs times and keeps the last one. */
static gr_status build_bvh(const gr_mesh *mesh, const gr_bvh_config *cfg, int runs, void **tree,
                           void **scratch, gr_bvh **bvh, double *ms, gr_error *err)
{
    size_t tb = 0, sb = 0;
    double *dt = (double *)malloc(sizeof(double) * (size_t)runs);
    gr_status st = gr_bvh_build_size(mesh->n_tris, cfg, &tb, &sb, err);
    int r;
    *tree = NULL;
    *scratch = NULL;
    *bvh = NULL;
    if (st != GR_OK) {
        free(dt);
        return st;
    }
    /* The BVH wants 16-byte aligned tree memory (cli_alloc16). */
    *tree = cli_alloc16(tb);
    *scratch = cli_alloc16(sb);
    if (dt == NULL || *tree == NULL || *scratch == NULL) {
        free(dt);
        return gr_error_set(err, GR_ENOMEM, "out of memory for the BVH");
    }
    for (r = 0; r < runs && st == GR_OK; r++) {
        double t0 = cli_now();
        st = gr_bvh_build(mesh, cfg, *tree, tb, *scratch, sb, bvh, err);
        dt[r] = cli_now() - t0;
    }
    if (st == GR_OK) {
        *ms = bench_median(dt, runs) * 1e3;
    }
    free(dt);
    return st;
}

static gr_status bench_mesh(const char *name, const gr_mesh *mesh, const bench_opts *o, int all,
                            mesh_report *rep, gr_error *err)
{
    void *tree = NULL, *scratch = NULL;
    gr_bvh *bvh = NULL;
    anchor *emb = NULL;
    gr_ray *arays = NULL, *sub = NULL;
    bset b;
    cbuf *bufs = NULL;
    uint8_t *out_bvh = NULL, *out_exh = NULL, *out_emb = NULL, *out_seg = NULL, *out_seg_emb = NULL;
    uint32_t *prim_bvh = NULL, *prim_exh = NULL, *prim_emb = NULL;
    gr_real *t_bvh = NULL, *t_exh = NULL, *t_emb = NULL;
    long n_a = 0, n_b = 0, n_max, i, stride;
    size_t emb_bytes = 0;
    int s, runs = o->runs, exh_runs = (o->runs < 3) ? o->runs : 3;
    double budget = o->quick ? EXHAUSTIVE_BUDGET_QUICK : EXHAUSTIVE_BUDGET;
    gr_real x0, x1, z0, z1;
    gr_status st;

    memset(rep, 0, sizeof *rep);
    memset(&b, 0, sizeof b);
    snprintf(rep->name, sizeof rep->name, "%s", name);
    rep->n_tris = mesh->n_tris;
    rep->sets[0].name = "a_reflection_anyhit";
    rep->sets[0].label = "(a) reflection, any-hit";
    rep->sets[1].name = "a_reflection_closest";
    rep->sets[1].label = "(a) reflection, closest";
    rep->sets[2].name = "b_refracted_anyhit";
    rep->sets[2].label = "(b) refracted, any-hit";
    rep->sets[SET_B_WATER].name = "b_water_segments_anyhit";
    rep->sets[SET_B_WATER].label = "(b) water segments only";
    rep->sets[SET_B_AIR].name = "b_air_segments_anyhit";
    rep->sets[SET_B_AIR].label = "(b) air segments only";
    rep->sets[SET_C].name = "c_batch_dir_anyhit";
    rep->sets[SET_C].label = "(c) batch by direction";

    st = build_bvh(mesh, &o->cfg, runs, &tree, &scratch, &bvh, &rep->build_ms, err);
    if (st != GR_OK) {
        free(tree);
        free(scratch);
        return st;
    }
    free(scratch);
    scratch = NULL;
    gr_bvh_get_stats(bvh, &rep->st);
    rep->bytes_per_tri = (mesh->n_tris > 0) ? (double)rep->st.tree_bytes / (double)mesh->n_tris : 0.0;
    if (anchor_available()) {
        emb = anchor_build(mesh, cli_now, &rep->emb_build_ms, &emb_bytes);
        rep->has_emb = (emb != NULL);
        rep->emb_bytes_per_tri = (mesh->n_tris > 0) ? (double)emb_bytes / (double)mesh->n_tris : 0.0;
    }

    /* The ray sets. The footprint of (b): the chamber of the built-in
     * caves, or an OBJ's bounding box in x and z. */
    n_a = make_aset(bvh, o->width, o->height, &arays);
    /* (a) is small (125 000 rays, about 6 ms on 2 threads), and a run that
     * short is at the mercy of any hiccup of this VM. So each timed run of
     * (a) passes over the rays until it has answered A_MIN_RAYS (--quick:
     * once). That does not remove the VM's slow phases, which last longer
     * than a run: the 2-thread scale of (a) still spreads (docs/bench.md). */
    rep->a_reps = (o->quick || n_a <= 0) ? 1 : (int)((A_MIN_RAYS + n_a - 1) / n_a);
    if (strcmp(name, "builtin") == 0 || strcmp(name, "rough") == 0) {
        x0 = -12.0f;
        x1 = 12.0f;
        z0 = -54.0f;
        z1 = -2.0f;
    } else {
        x0 = z0 = FLT_MAX;
        x1 = z1 = -FLT_MAX;
        for (i = 0; i < (long)mesh->n_verts; i++) {
            x0 = gr_minr(x0, mesh->verts[i].x);
            x1 = gr_maxr(x1, mesh->verts[i].x);
            z0 = gr_minr(z0, mesh->verts[i].z);
            z1 = gr_maxr(z1, mesh->verts[i].z);
        }
        if (mesh->n_verts == 0) {
            x0 = z0 = -1.0f;
            x1 = z1 = 1.0f;
        }
    }
    if (n_a < 0 || !make_bset(&b, x0, x1, z0, z1, (uint32_t)o->dirs)) {
        st = gr_error_set(err, GR_ENOMEM, "out of memory for the rays");
        goto done;
    }
    n_b = (long)b.n_pts * (long)b.n_dirs * 2;
    n_max = (n_a > n_b) ? n_a : n_b;
    out_bvh = (uint8_t *)malloc((size_t)n_max + 1u);
    out_exh = (uint8_t *)malloc((size_t)n_max + 1u);
    out_emb = (uint8_t *)malloc((size_t)n_max + 1u);
    out_seg = (uint8_t *)malloc((size_t)n_max + 1u);
    out_seg_emb = (uint8_t *)malloc((size_t)n_max + 1u);
    prim_bvh = (uint32_t *)malloc(sizeof(uint32_t) * (size_t)(n_a + 1));
    prim_exh = (uint32_t *)malloc(sizeof(uint32_t) * (size_t)(n_a + 1));
    prim_emb = (uint32_t *)malloc(sizeof(uint32_t) * (size_t)(n_a + 1));
    t_bvh = (gr_real *)malloc(sizeof(gr_real) * (size_t)(n_a + 1));
    t_exh = (gr_real *)malloc(sizeof(gr_real) * (size_t)(n_a + 1));
    t_emb = (gr_real *)malloc(sizeof(gr_real) * (size_t)(n_a + 1));
    sub = (gr_ray *)malloc(sizeof(gr_ray) * (size_t)(n_max + 1));
    bufs = (cbuf *)calloc((size_t)all, sizeof *bufs);
    if (out_bvh == NULL || out_exh == NULL || out_emb == NULL || out_seg == NULL
        || out_seg_emb == NULL || prim_bvh == NULL
        || prim_exh == NULL || prim_emb == NULL || t_bvh == NULL || t_exh == NULL
        || t_emb == NULL || sub == NULL || bufs == NULL) {
        st = gr_error_set(err, GR_ENOMEM, "out of memory for the results");
        goto done;
    }
    for (s = 0; s < all; s++) {
        bufs[s].orgs = (gr_vec3 *)malloc(sizeof(gr_vec3) * b.n_pts);
        bufs[s].tmax = (gr_real *)malloc(sizeof(gr_real) * b.n_pts);
        if (bufs[s].orgs == NULL || bufs[s].tmax == NULL) {
            st = gr_error_set(err, GR_ENOMEM, "out of memory for the batches");
            goto done;
        }
    }

    /* Each set: the BVH, the exhaustive loop on a subsample and Embree,
     * timed interleaved (measure), then compared ray for ray. */
    {
        job jobs[MAX_JOBS];
        meas m[MAX_JOBS];
        long nr[MAX_JOBS];
        int rn[MAX_JOBS], th[MAX_JOBS], nj;
        long n_sub, mis;

        /* ---- (a) any-hit ---- */
        stride = pick_stride(n_a, budget, mesh->n_tris);
        for (n_sub = 0, i = 0; i < n_a; i += stride) {
            sub[n_sub++] = arays[i];
        }
        memset(jobs, 0, sizeof jobs);
        jobs[0].k = K_STORED;
        jobs[0].occ = bvh_occ;
        jobs[0].eng = bvh;
        jobs[0].rays = arays;
        jobs[0].n = n_a;
        jobs[0].out = out_bvh;
        jobs[0].reps = rep->a_reps;
        jobs[1].k = K_SUB_OCC;
        jobs[1].occ = mesh_occ;
        jobs[1].eng = mesh;
        jobs[1].rays = sub;
        jobs[1].n = n_sub;
        jobs[1].out = out_exh;
        jobs[2] = jobs[0];
        jobs[2].occ = emb_occ;
        jobs[2].eng = emb;
        jobs[2].out = out_emb;
        nj = (emb != NULL) ? 3 : 2;
        nr[0] = nr[2] = n_a;
        nr[1] = n_sub;
        rn[0] = rn[2] = runs;
        rn[1] = exh_runs;
        th[0] = th[2] = all;
        th[1] = 1;
        measure(jobs, nj, nr, rn, th, m);
        record_anyhit(&rep->sets[0], m, out_bvh, out_exh, stride, n_sub, out_emb, n_a,
                      emb != NULL);

        /* ---- (a) closest ---- */
        memset(jobs, 0, sizeof jobs);
        jobs[0].k = K_CLOSEST;
        jobs[0].hit = bvh_hit;
        jobs[0].eng = bvh;
        jobs[0].rays = arays;
        jobs[0].n = n_a;
        jobs[0].prim = prim_bvh;
        jobs[0].t = t_bvh;
        jobs[0].reps = rep->a_reps;
        jobs[1].k = K_SUB_HIT;
        jobs[1].hit = mesh_hit;
        jobs[1].eng = mesh;
        jobs[1].rays = sub;
        jobs[1].n = n_sub;
        jobs[1].prim = prim_exh;
        jobs[1].t = t_exh;
        jobs[2] = jobs[0];
        jobs[2].hit = emb_hit;
        jobs[2].eng = emb;
        jobs[2].prim = prim_emb;
        jobs[2].t = t_emb;
        /* And our any-hit on the same rays, timed in the same runs, for
         * closest hit over any-hit as a run-by-run ratio (issue 3's
         * target); its answers must be the closest hit's hit or miss. */
        jobs[nj] = jobs[0];
        jobs[nj].k = K_STORED;
        jobs[nj].occ = bvh_occ;
        jobs[nj].out = out_seg;
        nr[nj] = n_a;
        rn[nj] = runs;
        th[nj] = all;
        measure(jobs, nj + 1, nr, rn, th, m);
        rep->sets[1].bvh = m[0];
        rep->sets[1].exh = m[1];
        rep->closest_over_any_1 = m[nj].x0_1;
        rep->closest_over_any_all = m[nj].x0_all;
        for (mis = 0, i = 0; i < n_a; i++) {
            mis += (prim_bvh[i] != UINT32_MAX) != (out_seg[i] != 0);
        }
        rep->closest_any_mismatch = mis;
        /* The same arithmetic: the same triangle and the same t bits. */
        for (mis = 0, i = 0; i < n_sub; i++) {
            mis += prim_exh[i] != prim_bvh[i * stride]
                   || memcmp(&t_exh[i], &t_bvh[i * stride], sizeof(gr_real)) != 0;
        }
        rep->sets[1].exh_rays = n_sub;
        rep->sets[1].exh_mismatch = mis;
        if (emb != NULL) {
            /* Embree's arithmetic differs: count a different triangle (or
             * hit against miss) only. */
            for (mis = 0, i = 0; i < n_a; i++) {
                mis += prim_emb[i] != prim_bvh[i];
            }
            rep->sets[1].emb = m[2];
            rep->sets[1].has_emb = 1;
            rep->sets[1].emb_mismatch = mis;
        }

        /* ---- (b) single rays, and (c) the same rays as batches ---- */
        stride = pick_stride(n_b, budget, mesh->n_tris) | 1; /* odd: both segments */
        for (n_sub = 0, i = 0; i < n_b; i += stride) {
            uint32_t p = (uint32_t)(i / (2L * (long)b.n_dirs));
            uint32_t j = (uint32_t)((i / 2) % (long)b.n_dirs);
            sub[n_sub++] = b_ray(&b, p, j, (int)(i & 1));
        }
        memset(jobs, 0, sizeof jobs);
        jobs[0] = b_job(K_B, bvh_occ, bvh, &b, 0, out_bvh);
        jobs[1].k = K_SUB_OCC;
        jobs[1].occ = mesh_occ;
        jobs[1].eng = mesh;
        jobs[1].rays = sub;
        jobs[1].n = n_sub;
        jobs[1].out = out_exh;
        jobs[2] = b_job(K_B, emb_occ, emb, &b, 0, out_emb);
        nr[0] = nr[2] = n_b;
        nr[1] = n_sub;
        measure(jobs, nj, nr, rn, th, m);
        record_anyhit(&rep->sets[2], m, out_bvh, out_exh, stride, n_sub, out_emb, n_b,
                      emb != NULL);
        /* (b)'s two kinds of segment alone, BVH and Embree interleaved
         * (where each engine wins or loses); each answer must be the one
         * it gave in (b). The exhaustive loop is not run again. */
        for (s = 0; s < 2; s++) {
            set_report *e = &rep->sets[SET_B_WATER + s];
            long k;
            jobs[0] = b_job(K_BSEG, bvh_occ, bvh, &b, s, out_seg);
            jobs[1] = b_job(K_BSEG, emb_occ, emb, &b, s, out_seg_emb);
            measure_segs(jobs, (emb != NULL) ? 2 : 1, n_b / 2, runs, all, m);
            e->bvh = m[0];
            for (mis = 0, k = s; k < n_b; k += 2) {
                mis += out_seg[k] != out_bvh[k];
            }
            e->exh_mismatch = mis;
            e->exh_rays = 0;
            if (emb != NULL) {
                for (mis = 0, k = s; k < n_b; k += 2) {
                    mis += out_seg_emb[k] != out_emb[k];
                }
                e->emb = m[1];
                e->has_emb = 1;
                e->emb_mismatch = mis;
            }
        }
        /* --closest-b: the closest hit on each kind of segment, timed
         * beside our any-hit on the same segments; the closest hit's hit
         * or miss must be the any-hit's of (b). */
        for (s = 0; o->closest_b && s < 2; s++) {
            long k;
            jobs[0] = b_job(K_BSEG, bvh_closest_occ, bvh, &b, s, out_seg);
            jobs[1] = b_job(K_BSEG, bvh_occ, bvh, &b, s, out_seg_emb);
            measure_segs(jobs, 2, n_b / 2, runs, all, m);
            rep->closest_over_any_b[s][0] = m[1].x0_1;
            rep->closest_over_any_b[s][1] = m[1].x0_all;
            for (k = s; k < n_b; k += 2) {
                rep->closest_any_b_mismatch += (out_seg[k] != out_bvh[k])
                                               || (out_seg_emb[k] != out_bvh[k]);
            }
        }

        /* (c) against the BVH's single rays (b) (run again beside it, so
         * the two rates share the machine's state); the exhaustive and
         * Embree rates of (b) are the same rays'. */
        memset(jobs, 0, sizeof jobs);
        jobs[0].k = K_C;
        jobs[0].eng = bvh;
        jobs[0].b = &b;
        jobs[0].bufs = bufs;
        jobs[0].out = out_emb;
        measure(jobs, 1, nr, rn, th, m);
        rep->sets[SET_C].bvh = m[0];
        rep->sets[SET_C].exh = rep->sets[2].exh;
        rep->sets[SET_C].exh_rays = n_sub;
        rep->sets[SET_C].exh_mismatch = c_mismatches(&b, out_emb, out_bvh);
        if (emb != NULL) {
            rep->sets[SET_C].emb = rep->sets[2].emb;
            /* (b)'s pairing was with (b)'s BVH runs, not (c)'s. */
            rep->sets[SET_C].emb.x0_1 = 0.0;
            rep->sets[SET_C].emb.x0_all = 0.0;
            rep->sets[SET_C].has_emb = 1;
            rep->sets[SET_C].emb_mismatch = rep->sets[2].emb_mismatch;
        }
    }

done:
    if (bufs != NULL) {
        for (s = 0; s < all; s++) {
            free(bufs[s].orgs);
            free(bufs[s].tmax);
        }
    }
    free(bufs);
    free(sub);
    free(out_bvh);
    free(out_exh);
    free(out_emb);
    free(out_seg);
    free(out_seg_emb);
    free(prim_bvh);
    free(prim_exh);
    free(prim_emb);
    free(t_bvh);
    free(t_exh);
    free(t_emb);
    free(arays);
    free_bset(&b);
    anchor_free(emb);
    free(tree);
    return st;
}

/* ---- output ------------------------------------------------------------- */

static double ratio(double a, double b) { return (b > 0.0) ? a / b : 0.0; }

/* Ours over Embree on a set (all: at all threads): the median of the
 * run-by-run ratios where the two were timed in one measurement, else
 * ((c), whose Embree rate is (b)'s) the ratio of the medians. */
static double x_embree(const set_report *e, int all)
{
    double p = all ? e->emb.x0_all : e->emb.x0_1;
    if (p > 0.0) {
        return p;
    }
    return all ? ratio(e->bvh.mrays_all, e->emb.mrays_all) : ratio(e->bvh.mrays_1, e->emb.mrays_1);
}

static void print_table(const mesh_report *reps, int n, const bench_opts *o, int all)
{
    int k, s;
    printf("grotto bench bvh: %d run%s (median), 1 and %d threads%s; %s\n", o->runs,
           (o->runs == 1) ? "" : "s", all, GR_OPENMP ? "" : " (built without OpenMP)",
           anchor_name());
    printf("(b)/(c): %d grid points x %d directions x 2 segments; (a): water pixels of a %dx%d view,",
           (GRID_X * GRID_Z * GRID_LEVELS) + (GRID_X * GRID_Z), o->dirs, o->width, o->height);
    printf(" passes per timed run:");
    for (k = 0; k < n; k++) {
        printf("%s %s %d", (k > 0) ? "," : "", reps[k].name, reps[k].a_reps);
    }
    printf("\n\n");
    printf("%-10s %9s %9s %9s %7s %6s", "mesh", "triangles", "build ms", "bytes/tri", "nodes",
           "depth");
    if (anchor_available()) {
        printf(" %12s %13s", "Embree ms", "Embree B/tri");
    }
    printf("\n");
    for (k = 0; k < n; k++) {
        const mesh_report *r = &reps[k];
        printf("%-10s %9u %9.2f %9.1f %7u %6u", r->name, (unsigned)r->n_tris, r->build_ms,
               r->bytes_per_tri, (unsigned)r->st.n_nodes, (unsigned)r->st.max_depth);
        if (r->has_emb) {
            printf(" %12.2f %13.1f", r->emb_build_ms, r->emb_bytes_per_tri);
        }
        printf("\n");
    }
    printf("\nM rays/s (scale: all threads / 1; x exh: BVH / exhaustive loop, 1 thread; x Embree: "
           "ours / Embree, same threads; scale and x Embree are medians of run-by-run ratios)\n");
    printf("%-10s %-25s %9s %9s %8s %8s %6s %8s %8s %8s %7s %7s\n", "mesh", "ray set", "rays",
           "hits", "1 thr", "all thr", "scale", "x exh", "Embree 1", "Embree N", "x Emb 1",
           "x Emb N");
    for (k = 0; k < n; k++) {
        for (s = 0; s < N_SETS; s++) {
            const set_report *e = &reps[k].sets[s];
            printf("%-10s %-25s %9ld %9ld %8.2f %8.2f %6.2f", (s == 0) ? reps[k].name : "",
                   e->label, e->bvh.rays, e->bvh.hits, e->bvh.mrays_1, e->bvh.mrays_all,
                   e->bvh.scale);
            if (e->exh.mrays_1 > 0.0) {
                printf(" %8.1f", ratio(e->bvh.mrays_1, e->exh.mrays_1));
            } else {
                printf(" %8s", "-");
            }
            if (e->has_emb) {
                printf(" %8.2f %8.2f %7.2f %7.2f", e->emb.mrays_1, e->emb.mrays_all,
                       x_embree(e, 0), x_embree(e, 1));
            } else {
                printf(" %8s %8s %7s %7s", "-", "-", "-", "-");
            }
            printf("\n");
        }
    }
    printf("\n(a) closest hit / any-hit, ours, median of run-by-run ratios (1 thread, all "
           "threads):");
    for (k = 0; k < n; k++) {
        const set_report *ea = &reps[k].sets[SET_A_ANY], *ec = &reps[k].sets[SET_A_CLOSEST];
        printf("%s %s %.2f %.2f", (k > 0) ? ";" : "", reps[k].name, reps[k].closest_over_any_1,
               reps[k].closest_over_any_all);
        if (ea->has_emb && ec->has_emb) {
            printf(" (Embree's, of its medians: %.2f %.2f)", ratio(ec->emb.mrays_1, ea->emb.mrays_1),
                   ratio(ec->emb.mrays_all, ea->emb.mrays_all));
        }
    }
    printf("\n");
    if (o->closest_b) {
        printf("(b) closest hit / any-hit, ours, the same way (1 thread, all threads):");
        for (k = 0; k < n; k++) {
            printf("%s %s water segments %.2f %.2f, air segments %.2f %.2f", (k > 0) ? ";" : "",
                   reps[k].name, reps[k].closest_over_any_b[0][0],
                   reps[k].closest_over_any_b[0][1], reps[k].closest_over_any_b[1][0],
                   reps[k].closest_over_any_b[1][1]);
        }
        printf("\n");
    }
    printf("\nhit agreement (rays that differ):\n");
    for (k = 0; k < n; k++) {
        for (s = 0; s < N_SETS; s++) {
            const set_report *e = &reps[k].sets[s];
            if (s <= SET_B) {
                printf("  %-10s %-25s exhaustive %ld of %ld (hits %ld)", (s == 0) ? reps[k].name : "",
                       e->label, e->exh_mismatch, e->exh_rays, e->exh.hits);
            } else {
                printf("  %-10s %-25s (b) single rays %ld of %ld", "", e->label, e->exh_mismatch,
                       e->bvh.rays);
            }
            if (e->has_emb && s <= SET_B) {
                printf(", Embree %ld of %ld (hits %ld)", e->emb_mismatch, e->bvh.rays, e->emb.hits);
            } else if (e->has_emb && s != SET_C) {
                printf(", Embree against its (b) %ld", e->emb_mismatch);
            }
            printf("\n");
            if (s == SET_A_CLOSEST) {
                printf("  %-10s %-25s our any-hit, hit or miss, %ld of %ld\n", "",
                       "(a) closest vs any-hit", reps[k].closest_any_mismatch, e->bvh.rays);
            }
            if (s == SET_B_AIR && o->closest_b) {
                printf("  %-10s %-25s (b) single rays, hit or miss, %ld of %ld\n", "",
                       "(b) closest vs any-hit", reps[k].closest_any_b_mismatch,
                       reps[k].sets[SET_B].bvh.rays);
            }
        }
    }
}

static void print_json(const mesh_report *reps, int n, const bench_opts *o, int all)
{
    int k, s;
    printf("{\"bench\": \"bvh\", \"version\": \"%s\", \"runs\": %d, \"threads\": %d, "
           "\"openmp\": %s, \"directions\": %d, \"view\": [%d, %d], \"embree\": ",
           GR_VERSION_STRING, o->runs, all, GR_OPENMP ? "true" : "false", o->dirs, o->width,
           o->height);
    if (anchor_available()) {
        printf("\"%s\"", anchor_name());
    } else {
        printf("null");
    }
    printf(", \"meshes\": [");
    for (k = 0; k < n; k++) {
        const mesh_report *r = &reps[k];
        printf("%s{\"name\": \"%s\", \"triangles\": %u, ", (k > 0) ? ", " : "", r->name,
               (unsigned)r->n_tris);
        bench_json_num("build_ms", r->build_ms, 0);
        bench_json_num("bytes_per_tri", r->bytes_per_tri, 0);
        printf("\"nodes\": %u, \"leaves\": %u, \"max_depth\": %u, ", (unsigned)r->st.n_nodes,
               (unsigned)r->st.n_leaves, (unsigned)r->st.max_depth);
        bench_json_num("sah_cost", r->st.sah_cost, 0);
        printf("\"a_passes\": %d, ", r->a_reps);
        bench_json_num("closest_over_anyhit_1", r->closest_over_any_1, 0);
        bench_json_num("closest_over_anyhit_all", r->closest_over_any_all, 0);
        printf("\"closest_anyhit_mismatch\": %ld, ", r->closest_any_mismatch);
        if (o->closest_b) {
            printf("\"closest_over_anyhit_b\": {");
            bench_json_num("water_1", r->closest_over_any_b[0][0], 0);
            bench_json_num("water_all", r->closest_over_any_b[0][1], 0);
            bench_json_num("air_1", r->closest_over_any_b[1][0], 0);
            bench_json_num("air_all", r->closest_over_any_b[1][1], 1);
            printf("}, \"closest_anyhit_b_mismatch\": %ld, ", r->closest_any_b_mismatch);
        } else {
            printf("\"closest_over_anyhit_b\": null, \"closest_anyhit_b_mismatch\": null, ");
        }
        if (r->has_emb) {
            bench_json_num("embree_build_ms", r->emb_build_ms, 0);
            bench_json_num("embree_bytes_per_tri", r->emb_bytes_per_tri, 0);
        } else {
            printf("\"embree_build_ms\": null, \"embree_bytes_per_tri\": null, ");
        }
        printf("\"sets\": {");
        for (s = 0; s < N_SETS; s++) {
            const set_report *e = &reps[k].sets[s];
            printf("%s\"%s\": {\"rays\": %ld, \"hits\": %ld, ", (s > 0) ? ", " : "", e->name,
                   e->bvh.rays, e->bvh.hits);
            bench_json_num("mrays_1", e->bvh.mrays_1, 0);
            bench_json_num("mrays_all", e->bvh.mrays_all, 0);
            bench_json_num("scaling", e->bvh.scale, 0);
            if (e->exh.mrays_1 > 0.0) {
                bench_json_num("exhaustive_mrays_1", e->exh.mrays_1, 0);
                bench_json_num("ratio_exhaustive", ratio(e->bvh.mrays_1, e->exh.mrays_1), 0);
            } else {
                printf("\"exhaustive_mrays_1\": null, \"ratio_exhaustive\": null, ");
            }
            printf("\"exhaustive_rays\": %ld, \"exhaustive_mismatch\": %ld, ", e->exh_rays,
                   e->exh_mismatch);
            if (e->has_emb) {
                bench_json_num("embree_mrays_1", e->emb.mrays_1, 0);
                bench_json_num("embree_mrays_all", e->emb.mrays_all, 0);
                bench_json_num("ratio_embree_1", x_embree(e, 0), 0);
                bench_json_num("ratio_embree_all", x_embree(e, 1), 0);
                printf("\"embree_hits\": %ld, \"embree_mismatch\": %ld}", e->emb.hits,
                       e->emb_mismatch);
            } else {
                printf("\"embree_mrays_1\": null, \"embree_mrays_all\": null, "
                       "\"ratio_embree_1\": null, \"ratio_embree_all\": null, "
                       "\"embree_hits\": null, \"embree_mismatch\": null}");
            }
        }
        printf("}}");
    }
    printf("]}\n");
}

/* ---- the command ---------------------------------------------------------- */

int cli_bench(int argc, char **argv)
{
    bench_opts o;
    mesh_report reps[3];
    int n_reps = 0, i, all = 1, code = 0, k, s;
    gr_error err;
    gr_status st = GR_OK;
    gr_vec3 *v = NULL;
    uint32_t *idx = NULL;
    gr_mesh_data obj;
    gr_mesh mesh;
    uint32_t nv = 0, nt = 0;

    memset(&o, 0, sizeof o);
    memset(&obj, 0, sizeof obj);
    gr_error_clear(&err);
    o.runs = 5;
    o.dirs = 256;
    o.width = 640;
    o.height = 480;
    o.caves = 3;
    o.cfg = gr_bvh_config_default();
    if (argc < 2 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0) {
        if (argc < 2) {
            return cli_usage("bench needs a benchmark name: bvh, raster, transport, paper, "
                             "pareto or glow%s",
                             "");
        }
        cli_help_bench();
        return 0;
    }
    if (strcmp(argv[1], "raster") == 0) {
        return cli_bench_raster(argc, argv);
    }
    if (strcmp(argv[1], "transport") == 0) {
        return cli_bench_transport(argc, argv);
    }
    if (strcmp(argv[1], "paper") == 0) {
        return cli_bench_paper(argc, argv);
    }
    if (strcmp(argv[1], "pareto") == 0) {
        return cli_bench_pareto(argc, argv);
    }
    if (strcmp(argv[1], "glow") == 0) {
        return cli_bench_glow(argc, argv);
    }
    if (strcmp(argv[1], "bvh") != 0) {
        return cli_usage("unknown benchmark '%s' (there are: bvh, raster, transport, paper, "
                         "pareto, glow)",
                         argv[1]);
    }
    for (i = 2; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            cli_help_bench();
            return 0;
        }
        if (strcmp(a, "--json") == 0) {
            o.json = 1;
        } else if (strcmp(a, "--quick") == 0) {
            o.quick = 1;
        } else if (strcmp(a, "--closest-b") == 0) {
            o.closest_b = 1;
        } else if (strcmp(a, "--cave") == 0) {
            if (i + 1 >= argc) {
                return cli_usage("%s needs a value", a);
            }
            i++;
            if (strcmp(argv[i], "builtin") == 0) {
                o.caves = 1;
            } else if (strcmp(argv[i], "rough") == 0) {
                o.caves = 2;
            } else if (strcmp(argv[i], "all") == 0) {
                o.caves = 3;
            } else {
                return cli_usage("--cave '%s': expected builtin, rough or all", argv[i]);
            }
        } else if (strcmp(a, "--leaf") == 0 || strcmp(a, "--bins") == 0) {
            int val = 0, leaf = a[2] == 'l';
            if (i + 1 >= argc) {
                return cli_usage("%s needs a value", a);
            }
            if (!cli_parse_int(argv[i + 1], leaf ? 1 : 4, leaf ? 16 : 64, &val)) {
                return cli_usage(leaf ? "--leaf '%s': expected 1..16" : "--bins '%s': expected 4..64",
                                 argv[i + 1]);
            }
            if (leaf) {
                o.cfg.max_leaf_tris = val;
            } else {
                o.cfg.bins = val;
            }
            i++;
        } else if (strcmp(a, "--runs") == 0 || strcmp(a, "--threads") == 0
                   || strcmp(a, "--rays") == 0) {
            int val = 0;
            if (i + 1 >= argc) {
                return cli_usage("%s needs a value", a);
            }
            if (a[2] == 'r' && a[3] == 'u') {
                if (!cli_parse_int(argv[i + 1], 1, 1000, &val)) {
                    return cli_usage("--runs '%s': expected 1..1000", argv[i + 1]);
                }
                o.runs = val;
            } else if (a[2] == 't') {
                if (!cli_parse_int(argv[i + 1], 0, 256, &val)) {
                    return cli_usage("--threads '%s': expected 0..256 (0 = all cores)", argv[i + 1]);
                }
                o.threads = val;
            } else {
                if (!cli_parse_int(argv[i + 1], 1, 65536, &val)) {
                    return cli_usage("--rays '%s': expected 1..65536", argv[i + 1]);
                }
                o.dirs = val;
            }
            i++;
        } else if (a[0] == '-' && a[1] != '\0') {
            return cli_usage("unknown option '%s' for bench bvh", a);
        } else if (o.mesh_path != NULL) {
            return cli_usage("more than one mesh given ('%s')", a);
        } else {
            o.mesh_path = a;
        }
    }
    if (o.quick) {
        /* The smoke run: every code path, a fraction of a second each. */
        int dirs_given = 0, runs_given = 0;
        for (i = 2; i < argc; i++) {
            dirs_given |= strcmp(argv[i], "--rays") == 0;
            runs_given |= strcmp(argv[i], "--runs") == 0;
        }
        o.width = 160;
        o.height = 120;
        if (!dirs_given) {
            o.dirs = 8;
        }
        if (!runs_given) {
            o.runs = 1;
        }
    }
#if GR_OPENMP
    all = (o.threads > 0) ? o.threads : omp_get_max_threads();
#else
    all = 1;
#endif

    for (k = 0; k < 3 && st == GR_OK; k++) {
        const char *name = (k == 0) ? "builtin" : ((k == 1) ? "rough" : NULL);
        if (k == 0) {
            gr_cave_builtin_counts(&nv, &nt);
        } else if (k == 1) {
            gr_cave_rough_counts(&nv, &nt);
        } else if (o.mesh_path == NULL) {
            break;
        }
        if (k < 2 && ((o.caves >> k) & 1) == 0) {
            continue;
        }
        if (k < 2) {
            free(v);
            free(idx);
            v = (gr_vec3 *)malloc(sizeof(gr_vec3) * nv);
            idx = (uint32_t *)malloc(sizeof(uint32_t) * 3u * nt);
            if (v == NULL || idx == NULL) {
                st = gr_error_set(&err, GR_ENOMEM, "out of memory for the cave");
                break;
            }
            if (k == 0) {
                gr_cave_builtin_build(v, idx, &mesh);
            } else {
                gr_cave_rough_build(v, idx, &mesh);
            }
        } else {
            const char *base = strrchr(o.mesh_path, '/');
            st = gr_obj_load(o.mesh_path, NULL, &obj, &err);
            if (st == GR_OK) {
                mesh = gr_mesh_data_view(&obj);
                st = gr_mesh_validate(&mesh, &err);
            }
            if (st != GR_OK) {
                break;
            }
            name = (base != NULL) ? base + 1 : o.mesh_path;
        }
        st = bench_mesh(name, &mesh, &o, all, &reps[n_reps], &err);
        if (st == GR_OK) {
            n_reps++;
        }
    }
    free(v);
    free(idx);
    if (obj.verts != NULL || obj.idx != NULL) {
        gr_mesh_data_free(&obj);
    }
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }
    if (o.json) {
        print_json(reps, n_reps, &o, all);
    } else {
        print_table(reps, n_reps, &o, all);
    }
    /* The BVH must answer as the exhaustive loop does: a disagreement is
     * a bug, reported on stderr and by the exit status. */
    for (k = 0; k < n_reps; k++) {
        for (s = 0; s < N_SETS; s++) {
            if (reps[k].sets[s].exh_mismatch != 0) {
                fprintf(stderr, "grotto: bench: %s %s: the BVH disagrees with %s on %ld rays (a bug)\n",
                        reps[k].name, reps[k].sets[s].label,
                        (s <= SET_B) ? "the exhaustive loop" : "its own single rays of (b)",
                        reps[k].sets[s].exh_mismatch);
                code = EXIT_RUNTIME;
            }
        }
        if (reps[k].closest_any_mismatch != 0) {
            fprintf(stderr, "grotto: bench: %s (a): closest hit and any-hit disagree on hit or miss "
                            "on %ld rays (a bug)\n",
                    reps[k].name, reps[k].closest_any_mismatch);
            code = EXIT_RUNTIME;
        }
        if (reps[k].closest_any_b_mismatch != 0) {
            fprintf(stderr, "grotto: bench: %s (b): closest hit and any-hit disagree on hit or miss "
                            "on %ld segments (a bug)\n",
                    reps[k].name, reps[k].closest_any_b_mismatch);
            code = EXIT_RUNTIME;
        }
    }
    if (fflush(stdout) != 0) {
        code = EXIT_RUNTIME;
    }
    return code;
}
