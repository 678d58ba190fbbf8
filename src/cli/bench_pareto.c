/*
 * bench_pareto.c - `grotto bench pareto`: speed against accuracy. For each
 * scene, the fast path's quality knobs are swept one at a time from the
 * scene's own settings (the paper's by default) and the reference's spp
 * after them; each setting is measured for its precompute (the fields,
 * the sun map and the multiple-scattering grid: everything before the
 * first pixel), its frame (the median of --runs renders of every pixel's
 * parts at --size, on all threads) and its error against the converged
 * reference of the scene (--ref-spp, kept on disk under --cache, keyed by
 * the scene's every setting, the size, the spp and the cave's triangles,
 * so a rerun only measures). The error of a setting: the relative RMSE
 * over the water pixels of the total (reflection plus transmission), of
 * every part, and the 99th percentile of the pixels' error (the
 * channels' mean absolute difference) over the reference's mean, for the
 * total and the transmission. The charts plot the transmission's error:
 * the reflection is the reference's own code in both methods (docs/
 * transport.md), so in the total it only dilutes what the knobs change.
 * Out: pareto.csv and two log-log charts a scene (error against frame
 * time, and against precompute plus frame), the Pareto front marked, in
 * --out.
 */
#include "bench_int.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#if GR_OPENMP
#include <omp.h>
#endif

#define PT_MAX_SETS 2
#define PT_REF_VERSION 1u /* the reference cache's layout */

typedef struct pt_setting {
    const char *series;
    const char *label;
    int reference; /* 1: the reference at spp, else the fast path */
    int spp;
    const char *sets[PT_MAX_SETS];
    /* The convergence chart: the knob's size (points, rays, coefficients,
     * steps, samples: what its cost grows with) and the part whose error
     * it drives (an index of bt_part_names; -1: not an ordered knob). */
    double size;
    int part;
    /* > 0: --quality auto with this --max-error chooses the precompute's
     * settings (quality.c); its pilot's time counts as precompute */
    double quality;
} pt_setting;

static const pt_setting pt_full[] = {
    {"SH bands", "2 bands", 0, 0, {"render.sh_bands=2", NULL}, 4, 3, 0},
    {"SH bands", "3 bands", 0, 0, {"render.sh_bands=3", NULL}, 9, 3, 0},
    {"SH bands", "4 bands", 0, 0, {"render.sh_bands=4", NULL}, 16, 3, 0},
    {"SH bands", "6 bands", 0, 0, {"render.sh_bands=6", NULL}, 36, 3, 0},
    {"rays M", "M 192", 0, 0, {"render.rays=192", NULL}, 192, 3, 0},
    {"rays M", "M 768", 0, 0, {"render.rays=768", NULL}, 768, 3, 0},
    {"rays M", "M 3072", 0, 0, {"render.rays=3072", NULL}, 3072, 3, 0},
    {"volume levels", "K 32x32x2", 0, 0, {"render.volume_grid=32 32 2", NULL}, 2048, 5, 0},
    {"volume levels", "K 32x32x4", 0, 0, {"render.volume_grid=32 32 4", NULL}, 4096, 5, 0},
    {"volume levels", "K 32x32x8", 0, 0, {"render.volume_grid=32 32 8", NULL}, 8192, 5, 0},
    {"volume levels", "K 32x32x16", 0, 0, {"render.volume_grid=32 32 16", NULL}, 16384, 5, 0},
    {"volume grid", "K 16x16x8", 0, 0, {"render.volume_grid=16 16 8", NULL}, 2048, 5, 0},
    {"volume grid", "K 32x32x8", 0, 0, {"render.volume_grid=32 32 8", NULL}, 8192, 5, 0},
    {"volume grid", "K 48x48x8", 0, 0, {"render.volume_grid=48 48 8", NULL}, 18432, 5, 0},
    {"floor grid N", "N 8x8", 0, 0, {"render.floor_grid=8 8", NULL}, 64, 3, 0},
    {"floor grid N", "N 16x16", 0, 0, {"render.floor_grid=16 16", NULL}, 256, 3, 0},
    {"floor grid N", "N 32x32", 0, 0, {"render.floor_grid=32 32", NULL}, 1024, 3, 0},
    {"floor grid N", "N 64x64", 0, 0, {"render.floor_grid=64 64", NULL}, 4096, 3, 0},
    {"steps", "8 steps", 0, 0, {"render.steps=8", NULL}, 8, 4, 0},
    {"steps", "16 steps", 0, 0, {"render.steps=16", NULL}, 16, 4, 0},
    {"steps", "32 steps", 0, 0, {"render.steps=32", NULL}, 32, 4, 0},
    {"steps", "64 steps", 0, 0, {"render.steps=64", NULL}, 64, 4, 0},
    {"sun visibility", "grid", 0, 0, {"render.sun_visibility=grid", NULL}, 0, -1, 0},
    {"sun visibility", "map", 0, 0, {"render.sun_visibility=map", NULL}, 0, -1, 0},
    {"sun visibility", "traced", 0, 0, {"render.sun_visibility=traced", NULL}, 0, -1, 0},
    {"transmission tol", "tol 0", 0, 0, {"render.transmission_tol=0", NULL}, 0, -1, 0},
    {"transmission tol", "tol 0.02", 0, 0, {"render.transmission_tol=0.02", NULL}, 0, -1, 0},
    {"transmission tol", "tol 0.05", 0, 0, {"render.transmission_tol=0.05", NULL}, 0, -1, 0},
    {"transmission tol", "tol 0.1", 0, 0, {"render.transmission_tol=0.1", NULL}, 0, -1, 0},
    {"quality auto", "auto 0.2", 0, 0, {NULL, NULL}, 0, -1, 0.2},
    {"quality auto", "auto 0.05", 0, 0, {NULL, NULL}, 0, -1, 0.05},
    {"quality auto", "auto 0.02", 0, 0, {NULL, NULL}, 0, -1, 0.02},
    {"quality auto", "auto 0.01", 0, 0, {NULL, NULL}, 0, -1, 0.01},
    {"reference", "4 spp", 1, 4, {NULL, NULL}, 4, 1, 0},
    {"reference", "16 spp", 1, 16, {NULL, NULL}, 16, 1, 0},
    {"reference", "64 spp", 1, 64, {NULL, NULL}, 64, 1, 0},
    {"reference", "256 spp", 1, 256, {NULL, NULL}, 256, 1, 0},
};

/* A scene with render.scattering = multiple (the glow) sweeps these too:
 * the multiple-scattering grid's knobs, and single scattering itself as
 * a point, measured against the glow's reference (the light it leaves
 * out). The multiple part is part 7 (bt_part_names). */
static const pt_setting pt_ms[] = {
    {"scattering", "single", 0, 0, {"render.scattering=single", NULL}, 0, -1, 0},
    {"scattering", "multiple", 0, 0, {"render.scattering=multiple", NULL}, 0, -1, 0},
    {"MS grid", "MS 8x16x6", 0, 0, {"render.ms_grid=8 16 6", NULL}, 768, 7, 0},
    {"MS grid", "MS 16x40x10", 0, 0, {"render.ms_grid=16 40 10", NULL}, 6400, 7, 0},
    {"MS grid", "MS 24x60x15", 0, 0, {"render.ms_grid=24 60 15", NULL}, 21600, 7, 0},
    {"MS orders", "2 orders", 0, 0, {"render.ms_orders=2", NULL}, 2, 7, 0},
    {"MS orders", "4 orders", 0, 0, {"render.ms_orders=4", NULL}, 4, 7, 0},
    {"MS orders", "6 orders", 0, 0, {"render.ms_orders=6", NULL}, 6, 7, 0},
    {"MS orders", "8 orders", 0, 0, {"render.ms_orders=8", NULL}, 8, 7, 0},
    {"MS steps", "MS 8 steps", 0, 0, {"render.ms_steps=8", NULL}, 8, 7, 0},
    {"MS steps", "MS 16 steps", 0, 0, {"render.ms_steps=16", NULL}, 16, 7, 0},
    {"MS steps", "MS 32 steps", 0, 0, {"render.ms_steps=32", NULL}, 32, 7, 0},
};

/* --quick: a smoke test of the whole command (numbers meaningless). */
static const pt_setting pt_quick[] = {
    {"SH bands", "2 bands", 0, 0, {"render.sh_bands=2", NULL}, 4, 3, 0},
    {"SH bands", "4 bands", 0, 0, {"render.sh_bands=4", NULL}, 16, 3, 0},
    {"steps", "8 steps", 0, 0, {"render.steps=8", NULL}, 8, 4, 0},
    {"steps", "32 steps", 0, 0, {"render.steps=32", NULL}, 32, 4, 0},
    {"reference", "2 spp", 1, 2, {NULL, NULL}, 2, 1, 0},
    {"reference", "8 spp", 1, 8, {NULL, NULL}, 8, 1, 0},
    {"scattering", "single", 0, 0, {"render.scattering=single", NULL}, 0, -1, 0},
    {"MS grid", "MS 4x8x4", 0, 0, {"render.ms_grid=4 8 4", NULL}, 128, 7, 0},
};
#define PT_QUICK_SINGLE 6 /* pt_quick's rows without its glow rows */

#define PT_MAX_POINTS 96
#define PT_MAX_SCENES 16
#define PT_MAX_SERIES 16

/* One setting's measurement. */
typedef struct pt_point {
    const pt_setting *set;
    uint64_t key; /* the scene it measured: equal keys are one measurement */
    double pre_s, frame_ms, err[BT_N_PARTS];
    double err_total, p99_total, p99_tr; /* the total and the transmission's p99 */
} pt_point;

void cli_help_bench_pareto(void)
{
    printf("usage: grotto bench pareto [SCENE...] [--out DIR] [--cache DIR] [--size WxH]\n"
           "                           [--ref-spp N] [--runs N] [--quick]\n"
           "                           [--set section.key=value]...\n"
           "\n"
           "Speed against accuracy (docs/bench.md): for each scene (a file, or builtin;\n"
           "default: the built-in grotto, demos/paper.ini, demos/open-sea.ini and\n"
           "tests/scenes/underwater-opening.ini, from the source tree), the fast path's\n"
           "knobs swept one at a time (SH bands, M, K, N, steps, the sun's visibility)\n"
           "and the reference's spp, each measured for its precompute, its frame (median\n"
           "of --runs, default 3, at --size, default 160x120, all threads) and its error\n"
           "against the converged reference (--ref-spp, default 4096; kept in --cache,\n"
           "default build/pareto-cache, so reruns only measure). Writes DIR/pareto.csv\n"
           "and DIR/pareto-SCENE-frame.svg and -total.svg, and DIR/convergence-SCENE.svg:\n"
           "each knob's error (of the part it drives) against its size (default DIR:\n"
           "build/pareto; docs/limits.md).\n"
           "The scenes are rendered with single scattering (the paper's model) unless\n"
           "--set render.scattering=multiple: then the multiple-scattering grid's knobs\n"
           "(MS grid, orders, steps) and single scattering as a point are swept too, each\n"
           "against the glow's reference (heavier: docs/bench.md gives a smaller size).\n"
           "--set applies to every scene. --quick: a smoke test (numbers meaningless).\n");
}

/* FNV-1a over n bytes, then mixed. */
static uint64_t hash_bytes(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = (const unsigned char *)p;
    size_t i = 0;
    for (i = 0; i < n; i++) {
        h = (h ^ b[i]) * 0x100000001b3ull;
    }
    return gr_hash64(h);
}

/* What a render of s at w x h depends on: every setting (the scene's text
 * form) and the cave's triangles. */
static uint64_t scene_key(const gr_scene *s, const cli_world *world, int w, int h)
{
    char text[16384];
    size_t n = gr_scene_format(s, text, sizeof text);
    uint64_t k = 0xcbf29ce484222325ull;
    int size[2];
    size[0] = w;
    size[1] = h;
    k = hash_bytes(k, text, (n < sizeof text) ? n : sizeof text);
    k = hash_bytes(k, size, sizeof size);
    if (world->mesh.n_tris > 0) {
        k = hash_bytes(k, world->mesh.verts, sizeof(gr_vec3) * world->mesh.n_verts);
        k = hash_bytes(k, world->mesh.idx, sizeof(uint32_t) * 3u * world->mesh.n_tris);
    }
    return k;
}

/* The floats of the reference cache per pixel: the water flag and the
 * seven parts that are not sums (reflection, floor-sun, floor-sky,
 * scatter-sun, scatter-sky, rock-below, multiple). */
#define PT_FLOATS (1 + 7 * 3)

static void pack(const gr_shader_pixel *p, float *f)
{
    const gr_vec3 v[7] = {p->w.refl,     p->w.floor_sun,  p->w.floor_sky, p->w.scat_sun,
                          p->w.scat_sky, p->w.rock_below, p->w.multi};
    int k = 0;
    f[0] = (float)p->water;
    for (k = 0; k < 7; k++) {
        f[1 + 3 * k] = v[k].x;
        f[2 + 3 * k] = v[k].y;
        f[3 + 3 * k] = v[k].z;
    }
}

static void unpack(const float *f, gr_shader_pixel *p)
{
    gr_vec3 *v[7];
    int k = 0;
    memset(p, 0, sizeof *p);
    v[0] = &p->w.refl;
    v[1] = &p->w.floor_sun;
    v[2] = &p->w.floor_sky;
    v[3] = &p->w.scat_sun;
    v[4] = &p->w.scat_sky;
    v[5] = &p->w.rock_below;
    v[6] = &p->w.multi;
    p->water = (f[0] > 0.5f);
    for (k = 0; k < 7; k++) {
        *v[k] = gr_v3(f[1 + 3 * k], f[2 + 3 * k], f[3 + 3 * k]);
    }
}

/* The converged reference of s at w x h: read from the cache directory,
 * or rendered and written there (a failure to write is a notice). */
static gr_shader_pixel *converged(const gr_scene *base, cli_world *world, int w, int h, int spp,
                              int threads, const char *cache, gr_error *err)
{
    gr_scene t = *base;
    size_t n = (size_t)w * (size_t)h, i = 0;
    gr_shader_pixel *px = NULL;
    float *f = NULL;
    char path[4096];
    uint64_t key = 0;
    gr_cache_section sec;
    gr_cache_result why = GR_CACHE_OK;
    gr_error e2;
    t.render.method = GR_METHOD_REFERENCE;
    t.render.spp = spp;
    key = scene_key(&t, world, w, h) ^ PT_REF_VERSION;
    snprintf(path, sizeof path, "%s/ref-%016llx.cache", cache, (unsigned long long)key);
    f = (float *)cli_malloc(sizeof(float) * PT_FLOATS * n);
    if (f == NULL) {
        gr_error_set(err, GR_ENOMEM, "out of memory for the reference");
        return NULL;
    }
    sec.tag = GR_CACHE_TAG('P', 'R', 'E', 'F');
    sec.count = (uint64_t)PT_FLOATS * n;
    sec.data = f;
    if (gr_cache_read(path, key, &sec, 1, &why, &e2) == GR_OK) {
        px = (gr_shader_pixel *)cli_malloc(sizeof(gr_shader_pixel) * n);
        for (i = 0; px != NULL && i < n; i++) {
            unpack(&f[i * PT_FLOATS], &px[i]);
        }
    } else {
        if (why != GR_CACHE_MISSING) {
            fprintf(stderr, "grotto: %s (rendering the reference again)\n", e2.msg);
        }
        px = bt_render(&t, world, w, h, threads, NULL, err);
        for (i = 0; px != NULL && i < n; i++) {
            pack(&px[i], &f[i * PT_FLOATS]);
        }
        (void)mkdir(cache, 0777);
        if (px != NULL && gr_cache_write(path, key, &sec, 1, &e2) != GR_OK) {
            fprintf(stderr, "grotto: notice: the reference was not kept: %s\n", e2.msg);
        }
    }
    if (px == NULL && err->code == GR_OK) {
        gr_error_set(err, GR_ENOMEM, "out of memory for the reference");
    }
    free(f);
    return px;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x < y) ? -1 : ((x > y) ? 1 : 0);
}

/* The relative RMSE of the total (refl 1: reflection plus transmission)
 * or of the transmission (refl 0), and its 99th-percentile pixel error
 * (the channels' mean absolute difference over the reference's mean),
 * over the reference's water pixels. */
static void sum_error(const gr_shader_pixel *a, const gr_shader_pixel *b, size_t n, int refl,
                      double *rmse, double *p99)
{
    double num = 0.0, den = 0.0, mean = 0.0;
    double *e = (double *)cli_malloc(sizeof(double) * (n + 1u));
    size_t i = 0, m = 0;
    for (i = 0; i < n; i++) {
        gr_vec3 x, y;
        double d[3], r[3];
        int c = 0;
        if (!b[i].water) {
            continue;
        }
        x = bt_part(&a[i], 1);
        y = bt_part(&b[i], 1);
        if (refl) {
            x = gr_v3_add(x, bt_part(&a[i], 0));
            y = gr_v3_add(y, bt_part(&b[i], 0));
        }
        d[0] = (double)x.x - (double)y.x;
        d[1] = (double)x.y - (double)y.y;
        d[2] = (double)x.z - (double)y.z;
        r[0] = (double)y.x;
        r[1] = (double)y.y;
        r[2] = (double)y.z;
        for (c = 0; c < 3; c++) {
            num += d[c] * d[c];
            den += r[c] * r[c];
        }
        mean += (r[0] + r[1] + r[2]) / 3.0;
        if (e != NULL) {
            e[m] = ((d[0] < 0 ? -d[0] : d[0]) + (d[1] < 0 ? -d[1] : d[1]) +
                    (d[2] < 0 ? -d[2] : d[2])) /
                   3.0;
        }
        m++;
    }
    *rmse = (den > 0.0) ? gr_sqrt(num / den) : 0.0;
    *p99 = 0.0;
    if (e != NULL && m > 0 && mean > 0.0) {
        qsort(e, m, sizeof *e, cmp_double);
        *p99 = e[(size_t)((double)(m - 1) * 0.99)] / (mean / (double)m);
    }
    free(e);
}

/* Scene base with setting ps applied, into *out. */
static gr_status apply_setting(const gr_scene *base, const pt_setting *ps, gr_scene *out,
                               gr_error *err)
{
    gr_status st = GR_OK;
    int k = 0;
    *out = *base;
    for (k = 0; k < PT_MAX_SETS && ps->sets[k] != NULL && st == GR_OK; k++) {
        st = gr_scene_set(out, ps->sets[k], err);
    }
    if (ps->reference) {
        out->render.method = GR_METHOD_REFERENCE;
        out->render.spp = ps->spp;
    }
    return st;
}

/* Measures setting ps of scene base against ref into *pt. */
static gr_status measure(const gr_scene *base, cli_world *world, const pt_setting *ps, int w,
                         int h, int runs, int threads, const gr_shader_pixel *ref, pt_point *pt,
                         gr_error *err)
{
    bt_ctx c;
    gr_shader_pixel *px = NULL;
    double fr[16], pilot_s = 0.0;
    size_t n = (size_t)w * (size_t)h;
    int r = 0, k = 0;
    gr_status st = GR_OK;
    memset(&c, 0, sizeof c);
    st = apply_setting(base, ps, &c.s, err);
    c.w = *world;
    if (st == GR_OK && ps->quality > 0.0) {
        cli_quality q;
        c.s.image.width = w;
        c.s.image.height = h;
        st = cli_quality_auto(&c.s, &c.w, ps->quality, threads, &q, err);
        pilot_s = q.pilot_s;
    }
    pt->set = ps;
    pt->key = scene_key(&c.s, world, w, h);
    px = (gr_shader_pixel *)cli_malloc(sizeof(gr_shader_pixel) * n);
    if (st == GR_OK && px == NULL) {
        st = gr_error_set(err, GR_ENOMEM, "out of memory for %dx%d pixels", w, h);
    }
    if (st == GR_OK) {
        st = bt_setup(&c, w, h, threads, NULL, err);
    }
    if (st == GR_OK) {
        pt->pre_s = c.r.stats.precompute_s + c.r.stats.sun_map_s + c.r.stats.ms_s + pilot_s;
        for (r = 0; r < runs; r++) {
            double t0 = cli_now();
            bt_parts(&c, w, h, threads, px);
            fr[r] = (cli_now() - t0) * 1000.0;
        }
        pt->frame_ms = bench_median(fr, runs);
        for (k = 0; k < BT_N_PARTS; k++) {
            pt->err[k] = bt_rel_rmse(px, ref, n, k);
        }
        sum_error(px, ref, n, 1, &pt->err_total, &pt->p99_total);
        sum_error(px, ref, n, 0, &pt->err[1], &pt->p99_tr);
    }
    bt_free(&c);
    free(px);
    return st;
}

/* What the chart says of the scene in two numbers: the converged
 * reference's own noise, from its series' last (largest spp) point (the
 * error falls as 1/sqrt(spp): that point's error over sqrt(ref_spp /
 * spp)), and, at the scene's own settings (key base), the speed-up of
 * the fast path over the reference at the same error, by the same law. */
static double summary(const char *name, const pt_point *pt, int np, uint64_t base, int ref_spp)
{
    const pt_point *own = NULL, *last = NULL;
    double noise = 0.0;
    int i = 0;
    for (i = 0; i < np; i++) {
        if (pt[i].key == base && own == NULL) {
            own = &pt[i];
        }
        if (pt[i].set->reference && (last == NULL || pt[i].set->spp > last->set->spp)) {
            last = &pt[i];
        }
    }
    if (last == NULL || !(last->err[1] > 0.0)) {
        return 0.0;
    }
    noise = last->err[1] / gr_sqrt((double)ref_spp / (double)last->set->spp);
    printf("  %s: the reference's own noise about %.4f (its %d-spp point's %.4f over "
           "sqrt(%d / %d))\n",
           name, noise, last->set->spp, last->err[1], ref_spp, last->set->spp);
    if (own != NULL && own->err[1] > 0.0 && own->frame_ms > 0.0) {
        double r = last->err[1] / own->err[1];
        double spp = (double)last->set->spp * r * r, ms = last->frame_ms * r * r;
        printf("  %s: at its own settings the fast path's error %.4f; the reference reaches it "
               "at about %.0f spp in %.0f ms: %.0fx the fast frame (%.1f ms), %.2fx its "
               "precompute and frame\n",
               name, own->err[1], spp, ms, ms / own->frame_ms, own->frame_ms,
               ms / (own->frame_ms + 1000.0 * own->pre_s));
    }
    return noise;
}

/* "builtin" or the scene file's name without directory and extension. */
static void scene_name(const char *path, char *out, size_t cap)
{
    const char *b = path, *q = NULL;
    size_t len = 0;
    if (path == NULL) {
        snprintf(out, cap, "builtin");
        return;
    }
    for (q = path; *q != '\0'; q++) {
        if (*q == '/') {
            b = q + 1;
        }
    }
    len = strlen(b);
    q = strrchr(b, '.');
    if (q != NULL && q != b) {
        len = (size_t)(q - b);
    }
    snprintf(out, cap, "%.*s", (int)len, b);
}

/* The charts of one scene's points: error of the total against the
 * frame time, and against precompute plus frame. */
static gr_status charts(const char *out, const char *name, const pt_point *pt, int np, int w,
                        int h, double noise, unsigned char *front_frame,
                        unsigned char *front_total, gr_error *err)
{
    bench_series ser[PT_MAX_SERIES];
    double xf[PT_MAX_POINTS], xt[PT_MAX_POINTS], y[PT_MAX_POINTS];
    const char *labels[PT_MAX_POINTS];
    int ns = 0, i = 0, first[PT_MAX_SERIES];
    char path[4096], title[512], xlabel[256];
    gr_status st = GR_OK;
    /* the settings are grouped by series: a series is a run of points */
    for (i = 0; i < np; i++) {
        xf[i] = pt[i].frame_ms;
        xt[i] = pt[i].pre_s + pt[i].frame_ms / 1000.0;
        y[i] = pt[i].err[1];
        labels[i] = pt[i].set->label;
        if (ns == 0 || strcmp(ser[ns - 1].name, pt[i].set->series) != 0) {
            if (ns == PT_MAX_SERIES) {
                break;
            }
            first[ns] = i;
            ser[ns].name = pt[i].set->series;
            ser[ns].n = 0;
            ser[ns].labels = &labels[i];
            ser[ns].x = &xf[i];
            ser[ns].y = &y[i];
            ns++;
        }
        ser[ns - 1].n++;
    }
    bench_pareto_front(xf, y, np, front_frame);
    bench_pareto_front(xt, y, np, front_total);
    snprintf(path, sizeof path, "%s/pareto-%s-frame.svg", out, name);
    snprintf(title, sizeof title, "%s: error against frame time (%dx%d)", name, w, h);
    snprintf(xlabel, sizeof xlabel, "frame time at %dx%d, all threads (ms)", w, h);
    st = bench_svg_chart(path, title, xlabel, "transmitted light: relative RMSE, water pixels",
                         ser, ns, front_frame, noise, "the reference's own noise", err);
    for (i = 0; i < ns; i++) {
        ser[i].x = &xt[first[i]];
    }
    if (st == GR_OK) {
        snprintf(path, sizeof path, "%s/pareto-%s-total.svg", out, name);
        snprintf(title, sizeof title, "%s: error against precompute + frame (%dx%d)", name, w, h);
        st = bench_svg_chart(path, title, "precompute + one frame, all threads (s)",
                             "transmitted light: relative RMSE, water pixels", ser, ns,
                             front_total, noise, "the reference's own noise", err);
    }
    return st;
}

/* The convergence chart of one scene: for every ordered knob, the error
 * of the part it drives against its size relative to the smallest tried
 * (docs/limits.md, Convergence). */
static gr_status convergence_chart(const char *out, const char *name, const pt_point *pt, int np,
                                   int w, int h, double noise, gr_error *err)
{
    bench_series ser[PT_MAX_SERIES];
    double x[PT_MAX_POINTS], y[PT_MAX_POINTS];
    const char *labels[PT_MAX_POINTS];
    char names[PT_MAX_SERIES][96];
    int ns = 0, i = 0, k = 0;
    double first = 1.0;
    const char *cur = NULL;
    char path[4096], title[512];
    for (i = 0; i < np; i++) {
        const pt_setting *ps = pt[i].set;
        if (ps->part < 0 || ps->size <= 0.0) {
            continue;
        }
        if (cur == NULL || strcmp(cur, ps->series) != 0) {
            if (ns == PT_MAX_SERIES) {
                break;
            }
            snprintf(names[ns], sizeof names[ns], "%s: %s", ps->series, bt_part_names[ps->part]);
            ser[ns].name = names[ns];
            ser[ns].n = 0;
            ser[ns].x = &x[k];
            ser[ns].y = &y[k];
            ser[ns].labels = &labels[k];
            first = ps->size;
            cur = ps->series;
            ns++;
        }
        x[k] = ps->size / first;
        y[k] = pt[i].err[ps->part];
        labels[k] = ps->label;
        ser[ns - 1].n++;
        k++;
    }
    snprintf(path, sizeof path, "%s/convergence-%s.svg", out, name);
    snprintf(title, sizeof title, "%s: each knob's error as it grows (%dx%d)", name, w, h);
    return bench_svg_chart(path, title,
                           "the knob's size / the smallest tried (points, rays, coefficients, "
                           "steps, samples)",
                           "the part it drives: relative RMSE, water pixels", ser, ns, NULL, noise,
                           "the reference's own noise in the transmission", err);
}

int cli_bench_pareto(int argc, char **argv)
{
    static const char *const defaults[] = {NULL, "demos/paper.ini", "demos/open-sea.ini",
                                           "tests/scenes/underwater-opening.ini"};
    const char *scenes[PT_MAX_SCENES];
    const char *out = "build/pareto", *cache = "build/pareto-cache";
    const char *sets[256];
    int n_scenes = 0, n_sets = 0, i = 0, quick = 0, runs = 3, ref_spp = 4096, w = 160, h = 120;
    int all = 1, sc = 0, np_set = 0, np_single = 0, np_all = 0;
    static pt_setting all_set[PT_MAX_POINTS];
    const pt_setting *settings = all_set;
    char csv_path[4096];
    bench_buf csv;
    struct stat sb;
    gr_status st = GR_OK;
    gr_error err;

    memset(&err, 0, sizeof err);
    for (i = 2; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            cli_help_bench_pareto();
            return 0;
        } else if (strcmp(a, "--quick") == 0) {
            quick = 1;
        } else if ((strcmp(a, "--runs") == 0 || strcmp(a, "--ref-spp") == 0) && i + 1 < argc) {
            int *dst = (strcmp(a, "--runs") == 0) ? &runs : &ref_spp;
            int hi = (dst == &runs) ? 16 : 1048576;
            if (!cli_parse_int(argv[i + 1], 1, hi, dst)) {
                return cli_usage("%s: expected an integer in range", a);
            }
            i++;
        } else if (strcmp(a, "--size") == 0 && i + 1 < argc) {
            if (sscanf(argv[i + 1], "%dx%d", &w, &h) != 2 || w < 1 || h < 1 || w > 4096 ||
                h > 4096) {
                return cli_usage("--size '%s': expected WIDTHxHEIGHT up to 4096x4096", argv[i + 1]);
            }
            i++;
        } else if ((strcmp(a, "--out") == 0 || strcmp(a, "--cache") == 0) && i + 1 < argc) {
            if (strcmp(a, "--out") == 0) {
                out = argv[++i];
            } else {
                cache = argv[++i];
            }
        } else if (strcmp(a, "--set") == 0 && i + 1 < argc) {
            if (n_sets >= 256) {
                return cli_usage("too many --set options%s", "");
            }
            sets[n_sets++] = argv[++i];
        } else if (a[0] != '-') {
            if (n_scenes >= PT_MAX_SCENES) {
                return cli_usage("at most 16 scenes (at '%s')", a);
            }
            /* "builtin": the built-in scene */
            scenes[n_scenes++] = (strcmp(a, "builtin") == 0) ? NULL : a;
        } else {
            return cli_usage("unknown argument '%s' for bench pareto", a);
        }
    }
    if (n_scenes == 0) {
        for (i = 0; i < 4; i++) {
            scenes[n_scenes++] = defaults[i];
        }
    }
    /* the sweep: pt_full, then pt_ms for the scenes with the glow */
    np_single = (int)(sizeof pt_full / sizeof pt_full[0]);
    np_all = np_single + (int)(sizeof pt_ms / sizeof pt_ms[0]);
    memcpy(all_set, pt_full, sizeof pt_full);
    memcpy(&all_set[np_single], pt_ms, sizeof pt_ms);
    if (quick) {
        np_single = PT_QUICK_SINGLE;
        np_all = (int)(sizeof pt_quick / sizeof pt_quick[0]);
        memcpy(all_set, pt_quick, sizeof pt_quick);
        runs = 1;
        ref_spp = 32;
        w = 32;
        h = 24;
    }
    (void)mkdir(out, 0777);
    if (stat(out, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
        return cli_fail(GR_EIO, "--out: the directory cannot be made");
    }
    csv.cap = 4096u + (size_t)n_scenes * (size_t)np_all * 512u;
    csv.len = 0;
    csv.overflow = 0;
    csv.p = (char *)cli_malloc(csv.cap);
    if (csv.p == NULL) {
        return cli_fail(GR_ENOMEM, "out of memory");
    }
    bench_put(&csv, "scene,series,setting,precompute_s,frame_ms,err_total,p99_total,"
                    "p99_transmission");
    for (i = 0; i < BT_N_PARTS; i++) {
        bench_put(&csv, ",err_%s", bt_part_names[i]);
    }
    bench_put(&csv, ",knob_size,knob_part,front_frame,front_total\n");
    printf("grotto bench pareto: %dx%d, reference %d spp, frames median of %d\n", w, h, ref_spp,
           runs);
    for (sc = 0; sc < n_scenes && st == GR_OK; sc++) {
        cli_scene_opts o;
        gr_scene s;
        cli_world world;
        gr_shader_pixel *ref = NULL;
        pt_point pt[PT_MAX_POINTS];
        unsigned char ff[PT_MAX_POINTS], ft[PT_MAX_POINTS];
        char name[256];
        int p = 0, q = 0;
        memset(&o, 0, sizeof o);
        memset(&world, 0, sizeof world);
        o.path = scenes[sc];
        /* the paper's model unless a --set asks for the glow */
        o.sets[o.n_sets++] = "render.scattering=single";
        for (i = 0; i < n_sets; i++) {
            o.sets[o.n_sets++] = sets[i];
        }
        if (quick) {
            o.sets[o.n_sets++] = "render.rays=32";
        }
        scene_name(o.path, name, sizeof name);
        st = bt_load(&o, &s, &world, &all, &err);
        np_set = (st == GR_OK && s.render.multiple) ? np_all : np_single;
        if (st == GR_OK) {
            ref = converged(&s, &world, w, h, ref_spp, all, cache, &err);
            st = (ref == NULL) ? err.code : GR_OK;
        }
        for (p = 0; p < np_set && st == GR_OK; p++) {
            /* a setting equal to one measured already (the scene's own
             * value of the knob) is that measurement */
            gr_scene t;
            uint64_t key = 0;
            st = apply_setting(&s, &settings[p], &t, &err);
            if (st != GR_OK) {
                break;
            }
            key = scene_key(&t, &world, w, h);
            for (q = 0; q < p && pt[q].key != key; q++) {
            }
            if (q < p && !(settings[p].quality > 0.0)) {
                /* (an auto point's settings are its pilot's: measured) */
                pt[p] = pt[q];
                pt[p].set = &settings[p];
            } else {
                st = measure(&s, &world, &settings[p], w, h, runs, all, ref, &pt[p], &err);
            }
            if (st == GR_OK) {
                printf("  %-18s %-14s %-11s precompute %7.3f s  frame %8.2f ms  "
                       "transmission %.4f (p99 %.3f)  total %.4f\n",
                       name, settings[p].series, settings[p].label, pt[p].pre_s, pt[p].frame_ms,
                       pt[p].err[1], pt[p].p99_tr, pt[p].err_total);
                fflush(stdout);
            }
        }
        if (st == GR_OK) {
            gr_scene t = s;
            double noise = summary(name, pt, np_set, scene_key(&t, &world, w, h), ref_spp);
            st = charts(out, name, pt, np_set, w, h, noise, ff, ft, &err);
            if (st == GR_OK) {
                st = convergence_chart(out, name, pt, np_set, w, h, noise, &err);
            }
        }
        for (p = 0; p < np_set && st == GR_OK; p++) {
            bench_put(&csv, "%s,%s,%s,%.6g,%.6g,%.6g,%.6g,%.6g", name, settings[p].series,
                      settings[p].label, pt[p].pre_s, pt[p].frame_ms, pt[p].err_total,
                      pt[p].p99_total, pt[p].p99_tr);
            for (i = 0; i < BT_N_PARTS; i++) {
                bench_put(&csv, ",%.6g", pt[p].err[i]);
            }
            bench_put(&csv, ",%.6g,%s,%d,%d\n", settings[p].size,
                      (settings[p].part >= 0) ? bt_part_names[settings[p].part] : "-", ff[p], ft[p]);
        }
        free(ref);
        cli_free_world(&world);
    }
    if (st == GR_OK && csv.overflow) {
        st = gr_error_set(&err, GR_ENOMEM, "the CSV outgrew its buffer");
    }
    if (st == GR_OK) {
        snprintf(csv_path, sizeof csv_path, "%s/pareto.csv", out);
        st = gr_write_file_atomic(csv_path, csv.p, csv.len, &err);
    }
    free(csv.p);
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }
    printf("wrote %s/pareto.csv and three charts a scene in %s\n", out, out);
    return 0;
}
