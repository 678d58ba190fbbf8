/*
 * bench_transport.c - `grotto bench transport`: what the paper's fast
 * path costs and how far it is from the reference integrator.
 *
 *   precompute  the floor and volume fields at the scene's N, K, M (the
 *               paper's by default), 1 thread and all threads, median of
 *               --runs; and the paper's table 1 (K = 32 x 32 x {2, 4, 8,
 *               16}) on all threads, one run each;
 *   frame       a 640 x 480 render (ray-cast primary visibility, the fast
 *               transmission), 1 thread and all threads, median of runs;
 *   accuracy    at --size (default 160 x 120): every part of every water
 *               pixel by the fast path and by the reference (--spp), the
 *               relative RMSE over water pixels per part,
 *               sqrt(sum |fast - ref|^2 / sum |ref|^2) over the pixels and
 *               channels; the reference's own noise from a second run
 *               with another seed (the same measure between the two,
 *               divided by sqrt 2), so a figure near the noise means
 *               "no error measurable at this spp"; the same for the sun's
 *               visibility from the grid, for the paper's interface and
 *               for the paper's occlusion test (each against the
 *               reference of the default model).
 * Numbers are medians of wall-clock times on a shared machine: compare
 * ratios measured in the same run, never absolute figures across runs.
 */
#include "bench_int.h"
#include "cli.h"

#include <float.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if GR_OPENMP
#include <omp.h>
#endif

const char *const bt_part_names[BT_N_PARTS] = {"reflection", "transmission", "floor-sun",
                                                "floor-sky",  "scatter-sun",  "scatter-sky",
                                                "rock-below", "multiple"};

gr_vec3 bt_part(const gr_shader_pixel *p, int k)
{
    const gr_tr_parts *w = &p->w;
    switch (k) {
    case 0:
        return w->refl;
    case 1:
        return gr_v3_add(gr_v3_add(gr_v3_add(w->floor_sun, w->floor_sky),
                                   gr_v3_add(w->scat_sun, w->scat_sky)),
                         gr_v3_add(w->rock_below, w->multi));
    case 2:
        return w->floor_sun;
    case 3:
        return w->floor_sky;
    case 4:
        return w->scat_sun;
    case 5:
        return w->scat_sky;
    case 6:
        return w->rock_below;
    default:
        return w->multi;
    }
}

void cli_help_bench_transport(void)
{
    printf("usage: grotto bench transport [SCENE] [--size WxH] [--spp N] [--runs N] [--quick]\n"
           "                              [--accuracy] [--json] [--set section.key=value]...\n"
           "\n"
           "The paper's fast path against the reference integrator (docs/transport.md):\n"
           "precompute and frame times (1 thread and all threads, medians of --runs,\n"
           "default 3) and the relative RMSE over water pixels of every part of the\n"
           "image, fast against reference (--spp samples, default 256) at --size\n"
           "(default 160x120). --accuracy: the errors only, no timings. --quick: small\n"
           "sizes for a smoke test (numbers meaningless).\n");
}

void bt_free(bt_ctx *c)
{
    free(c->mem);
    c->mem = NULL;
}

/* Sets up the renderer of c->s at w x h over the files of the world c->w
 * (which the caller loaded), with the fields precomputed (timed into
 * *pre_s) and everything per sky prepared. */
gr_status bt_setup(bt_ctx *c, int w, int h, int threads, double *pre_s, gr_error *err)
{
    gr_renderer_desc d;
    size_t bytes = 0;
    gr_status st = GR_OK;
    memset(&d, 0, sizeof d);
    c->mem = NULL;
    c->s.image.width = w;
    c->s.image.height = h;
    c->threads = threads;
    d.scene = &c->s;
    d.mesh = (!c->s.cave.builtin && !c->s.cave.none) ? &c->w.mesh : NULL;
    d.envmap = (c->s.sky.kind == GR_SKY_ENVMAP) ? &c->w.envmap : NULL;
    d.primary = GR_PRIMARY_RAYCAST;
    d.threads = cli_threads(&c->threads);
    d.clock = cli_now;
    st = gr_renderer_size(&d, &bytes, err);
    if (st == GR_OK) {
        c->mem = malloc(bytes);
        if (c->mem == NULL) {
            return gr_error_set(err, GR_ENOMEM, "out of memory (%zu bytes)", bytes);
        }
        st = gr_renderer_init(&c->r, &d, c->mem, bytes, err);
    }
    if (st != GR_OK) {
        return st;
    }
    gr_renderer_precompute(&c->r);
    if (pre_s != NULL) {
        *pre_s = c->r.stats.precompute_s;
    }
    gr_renderer_prepare(&c->r);
    return GR_OK;
}

/* Every pixel's parts into px[w * h]. */
/* Every pixel's parts along camera rays, in the frame's bands of 16 rows
 * (render.transmission_tol's rule runs per band, as in the frame). */
void bt_parts(const bt_ctx *c, int w, int h, int threads, gr_shader_pixel *px)
{
    int b = 0, nb = (h + 15) / 16;
    size_t kb = gr_shader_blocks_size(w);
    (void)threads;
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
#endif
    for (b = 0; b < nb; b++) {
        int y0 = 16 * b, y1 = (y0 + 16 < h) ? (y0 + 16) : h;
        void *keep = malloc(kb);
        gr_shader_parts_rows(&c->r.fl, y0, y1, &px[(size_t)y0 * (size_t)w], keep);
        free(keep); /* NULL (no memory): every pixel marches, as tol 0 */
    }
}

/* sqrt(sum |a - b|^2 / sum |b|^2) of part k over the water pixels. */
double bt_rel_rmse(const gr_shader_pixel *a, const gr_shader_pixel *b, size_t n, int k)
{
    double num = 0.0, den = 0.0;
    size_t i = 0;
    for (i = 0; i < n; i++) {
        gr_vec3 x, y;
        if (!b[i].water) {
            continue;
        }
        x = bt_part(&a[i], k);
        y = bt_part(&b[i], k);
        num += ((double)x.x - (double)y.x) * ((double)x.x - (double)y.x) +
               ((double)x.y - (double)y.y) * ((double)x.y - (double)y.y) +
               ((double)x.z - (double)y.z) * ((double)x.z - (double)y.z);
        den += (double)y.x * (double)y.x + (double)y.y * (double)y.y + (double)y.z * (double)y.z;
    }
    return (den > 0.0) ? gr_sqrt(num / den) : 0.0;
}

/* The water pixels under the rock: the camera ray's point on the mean
 * surface has rock straight above it (the vault). mask[i] = 1 there. */
static size_t under_roof(const gr_scene *s, const cli_world *world, int w, int h,
                         unsigned char *mask)
{
    gr_camera cam;
    gr_error err;
    size_t n = 0;
    int x = 0, y = 0;
    if (gr_camera_init(&cam, &s->camera, w, h, &err) != GR_OK || world->mesh.n_tris == 0) {
        memset(mask, 0, (size_t)w * (size_t)h);
        return 0;
    }
    for (y = 0; y < h; y++) {
        for (x = 0; x < w; x++) {
            gr_ray r = gr_camera_ray(&cam, (gr_real)x + GR_R(0.5), (gr_real)y + GR_R(0.5));
            unsigned char *m = &mask[(size_t)y * (size_t)w + (size_t)x];
            *m = 0;
            if (r.dir.y < GR_R(0.0) && r.org.y > GR_R(0.0)) {
                gr_real t = -r.org.y / r.dir.y;
                gr_ray up;
                up.org = gr_v3(r.org.x + t * r.dir.x, GR_R(1e-3), r.org.z + t * r.dir.z);
                up.dir = gr_v3(0.0f, 1.0f, 0.0f);
                up.tmin = GR_R(0.0);
                up.tmax = FLT_MAX;
                *m = (unsigned char)gr_bvh_occluded(world->bvh, &up);
                n += *m;
            }
        }
    }
    return n;
}

/* Mean of part k (channels averaged) over the water pixels of mask
 * (NULL: all of them). */
double bt_region_mean(const gr_shader_pixel *a, const unsigned char *mask, size_t n, int k)
{
    double sum = 0.0;
    size_t i = 0, m = 0;
    for (i = 0; i < n; i++) {
        if (a[i].water && (mask == NULL || mask[i])) {
            gr_vec3 x = bt_part(&a[i], k);
            sum += ((double)x.x + (double)x.y + (double)x.z) / 3.0;
            m++;
        }
    }
    return (m > 0) ? sum / (double)m : 0.0;
}

/* Parts both methods compute with the same code (agreeing by
 * construction, so printed as such, not as a measured 0): the reflection
 * where there is no cave (with one, the rock it reflects is lit by the
 * water's light, which each method computes with its own transmitted
 * light), the rock under the water, and the floor's sun light for a delta
 * sun traced at every step. */
static int shared_part(const gr_scene *s, int k)
{
    return (k == 0 && s->cave.none) || k == 6 ||
           (k == 2 && !(s->sun.angular_radius > 0.0f) && !s->render.sun_grid);
}

/* The parts of scene s (with its method) at w x h into a fresh array. */
gr_shader_pixel *bt_render(const gr_scene *s, cli_world *world, int w, int h, int threads,
                              double *secs, gr_error *err)
{
    bt_ctx c;
    gr_shader_pixel *px = (gr_shader_pixel *)malloc(sizeof(gr_shader_pixel) * (size_t)w * (size_t)h);
    double t0 = 0;
    memset(&c, 0, sizeof c);
    c.s = *s;
    c.w = *world;
    if (px == NULL) {
        gr_error_set(err, GR_ENOMEM, "out of memory for %dx%d pixels", w, h);
        return NULL;
    }
    if (bt_setup(&c, w, h, threads, NULL, err) != GR_OK) {
        bt_free(&c);
        free(px);
        return NULL;
    }
    t0 = cli_now();
    bt_parts(&c, w, h, threads, px);
    if (secs != NULL) {
        *secs = cli_now() - t0;
    }
    bt_free(&c);
    return px;
}

/* The scene of o and its world, for the fast path; *all: the threads
 * the benchmarks run on. */
gr_status bt_load(const cli_scene_opts *o, gr_scene *s, cli_world *world, int *all,
                         gr_error *err)
{
    gr_status st = cli_load_scene(o, s, err);
    if (st == GR_OK) {
        st = cli_load_world(s, world, err);
    }
    s->render.method = GR_METHOD_FAST;
    *all = 1;
#if GR_OPENMP
    *all = omp_get_max_threads();
#endif
    return st;
}

int cli_bench_transport(int argc, char **argv)
{
    cli_scene_opts o;
    gr_scene s;
    gr_error err;
    cli_world world;
    int i = 0, json = 0, quick = 0, runs = 3, spp = 256, aw = 160, ah = 120, r = 0, k = 0;
    int all = 1, fw = 640, fh = 480, acc_only = 0;
    double pre1[16], preA[16], fr1[16], frA[16], table[4];
    double m_pre1 = 0, m_preA = 0, m_fr1 = 0, m_frA = 0, t_fast = 0, t_ref = 0, t_grid = 0;
    double err_fast[BT_N_PARTS], err_grid[BT_N_PARTS], err_paper[BT_N_PARTS], err_occl[BT_N_PARTS];
    double noise[BT_N_PARTS], mean_ref[BT_N_PARTS], mean_paper[BT_N_PARTS], mean_fast[BT_N_PARTS];
    double roof_ref[BT_N_PARTS], roof_ref2[BT_N_PARTS], roof_fast[BT_N_PARTS];
    size_t n_roof = 0;
    unsigned char *mask = NULL;
    gr_shader_pixel *ref = NULL, *ref2 = NULL, *fast = NULL, *grid = NULL, *paper = NULL,
                *occl = NULL;
    gr_status st = GR_OK;

    memset(&o, 0, sizeof o);
    for (i = 2; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            cli_help_bench_transport();
            return 0;
        } else if (strcmp(a, "--json") == 0) {
            json = 1;
        } else if (strcmp(a, "--quick") == 0) {
            quick = 1;
        } else if (strcmp(a, "--accuracy") == 0) {
            acc_only = 1;
        } else if ((strcmp(a, "--runs") == 0 || strcmp(a, "--spp") == 0) && i + 1 < argc) {
            int *dst = (strcmp(a, "--runs") == 0) ? &runs : &spp;
            int hi = (dst == &runs) ? 16 : 1048576;
            if (!cli_parse_int(argv[i + 1], 1, hi, dst)) {
                return cli_usage("%s: expected an integer in range", a);
            }
            i++;
        } else if (strcmp(a, "--size") == 0 && i + 1 < argc) {
            if (sscanf(argv[i + 1], "%dx%d", &aw, &ah) != 2 || aw < 1 || ah < 1 || aw > 4096 ||
                ah > 4096) {
                return cli_usage("--size '%s': expected WIDTHxHEIGHT up to 4096x4096", argv[i + 1]);
            }
            i++;
        } else if (strcmp(a, "--set") == 0 && i + 1 < argc) {
            if (o.n_sets >= 256) {
                return cli_usage("too many --set options%s", "");
            }
            o.sets[o.n_sets++] = argv[++i];
        } else if (a[0] != '-' && o.path == NULL) {
            o.path = a;
        } else {
            return cli_usage("unknown argument '%s' for bench transport", a);
        }
    }
    if (quick) {
        runs = 1;
        spp = 8;
        aw = 32;
        ah = 24;
        fw = 64;
        fh = 48;
        o.sets[o.n_sets++] = "render.rays=32";
    }
    st = bt_load(&o, &s, &world, &all, &err);
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }

    /* precompute and frame, 1 thread and all */
    for (r = 0; r < runs && st == GR_OK && !acc_only; r++) {
        int pass = 0;
        for (pass = 0; pass < 2 && st == GR_OK; pass++) {
            int th = (pass == 0) ? 1 : all;
            bt_ctx c;
            gr_shader_pixel *px = NULL;
            double pre = 0, t0 = 0;
            memset(&c, 0, sizeof c);
            c.s = s;
            c.w = world;
            st = bt_setup(&c, fw, fh, th, &pre, &err);
            px = (gr_shader_pixel *)malloc(sizeof(gr_shader_pixel) * (size_t)fw * (size_t)fh);
            if (st == GR_OK && px == NULL) {
                st = gr_error_set(&err, GR_ENOMEM, "out of memory");
            }
            if (st == GR_OK) {
                t0 = cli_now();
                bt_parts(&c, fw, fh, th, px);
                if (pass == 0) {
                    pre1[r] = pre;
                    fr1[r] = cli_now() - t0;
                } else {
                    preA[r] = pre;
                    frA[r] = cli_now() - t0;
                }
            }
            free(px);
            bt_free(&c);
        }
    }
    if (st == GR_OK && !acc_only) {
        m_pre1 = bench_median(pre1, runs);
        m_preA = bench_median(preA, runs);
        m_fr1 = bench_median(fr1, runs);
        m_frA = bench_median(frA, runs);
    }
    /* the paper's table 1: K = 32 x 32 x layers, the precompute only */
    for (k = 0; k < 4 && st == GR_OK && !quick && !acc_only; k++) {
        static const int layers[4] = {2, 4, 8, 16};
        bt_ctx c;
        memset(&c, 0, sizeof c);
        c.s = s;
        c.s.render.volume_grid[0] = c.s.render.volume_grid[1] = 32;
        c.s.render.volume_grid[2] = layers[k];
        c.w = world;
        st = bt_setup(&c, 8, 8, all, &table[k], &err);
        bt_free(&c);
    }

    /* accuracy */
    if (st == GR_OK) {
        gr_scene t = s;
        t.render.method = GR_METHOD_REFERENCE;
        t.render.spp = spp;
        ref = bt_render(&t, &world, aw, ah, all, &t_ref, &err);
        t.render.seed = s.render.seed + 7919u;
        ref2 = (ref != NULL) ? bt_render(&t, &world, aw, ah, all, NULL, &err) : NULL;
        fast = (ref2 != NULL) ? bt_render(&s, &world, aw, ah, all, &t_fast, &err) : NULL;
        t = s;
        t.render.sun_grid = 1;
        grid = (fast != NULL) ? bt_render(&t, &world, aw, ah, all, &t_grid, &err) : NULL;
        t = s;
        t.render.paper_interface = 1;
        paper = (grid != NULL) ? bt_render(&t, &world, aw, ah, all, NULL, &err) : NULL;
        t = s;
        t.render.above_water_only = 1;
        occl = (paper != NULL) ? bt_render(&t, &world, aw, ah, all, NULL, &err) : NULL;
        if (occl == NULL) {
            st = (err.code != GR_OK) ? err.code : GR_ENOMEM;
        }
    }
    if (st == GR_OK) {
        size_t n = (size_t)aw * (size_t)ah;
        for (k = 0; k < BT_N_PARTS; k++) {
            err_fast[k] = bt_rel_rmse(fast, ref, n, k);
            err_grid[k] = bt_rel_rmse(grid, ref, n, k);
            err_paper[k] = bt_rel_rmse(paper, ref, n, k);
            err_occl[k] = bt_rel_rmse(occl, ref, n, k);
            noise[k] = bt_rel_rmse(ref2, ref, n, k) / gr_sqrt(2.0);
            mean_ref[k] = bt_region_mean(ref, NULL, n, k);
            mean_paper[k] = bt_region_mean(paper, NULL, n, k);
            mean_fast[k] = bt_region_mean(fast, NULL, n, k);
        }
        mask = (unsigned char *)malloc(n);
        if (mask == NULL) {
            st = gr_error_set(&err, GR_ENOMEM, "out of memory");
        } else {
            n_roof = under_roof(&s, &world, aw, ah, mask);
            for (k = 0; k < BT_N_PARTS; k++) {
                roof_ref[k] = bt_region_mean(ref, mask, n, k);
                roof_ref2[k] = bt_region_mean(ref2, mask, n, k);
                roof_fast[k] = bt_region_mean(fast, mask, n, k);
            }
        }
        free(mask);
    }
    free(ref);
    free(ref2);
    free(fast);
    free(grid);
    free(paper);
    free(occl);
    cli_free_world(&world);
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }

    if (json) {
        printf("{\"bench\": \"transport\", ");
        printf("\"N\": [%d, %d], \"K\": [%d, %d, %d], \"M\": %d, \"bands\": %d, \"threads\": %d, ",
               s.render.floor_grid[0], s.render.floor_grid[1], s.render.volume_grid[0],
               s.render.volume_grid[1], s.render.volume_grid[2], s.render.rays,
               s.render.sh_bands, all);
        bench_json_num("precompute_s_1", m_pre1, 0);
        bench_json_num("precompute_s_all", m_preA, 0);
        bench_json_num("frame_s_1", m_fr1, 0);
        bench_json_num("frame_s_all", m_frA, 0);
        if (!quick && !acc_only) {
            printf("\"table1_s\": [%.6g, %.6g, %.6g, %.6g], ", table[0], table[1], table[2],
                   table[3]);
        }
        printf("\"size\": [%d, %d], \"spp\": %d, ", aw, ah, spp);
        bench_json_num("reference_s", t_ref, 0);
        bench_json_num("fast_s", t_fast, 0);
        bench_json_num("fast_sun_grid_s", t_grid, 0);
        printf("\"parts\": {");
        for (k = 0; k < BT_N_PARTS; k++) {
            printf("\"%s\": {\"rrmse_fast\": %.6g, \"rrmse_sun_grid\": %.6g, "
                   "\"rrmse_paper_interface\": %.6g, \"rrmse_paper_occlusion\": %.6g, "
                   "\"reference_noise\": %.6g, \"mean_reference\": %.6g, "
                   "\"mean_fast\": %.6g, \"mean_paper_interface\": %.6g, "
                   "\"under_roof_reference\": %.6g, \"under_roof_reference2\": %.6g, "
                   "\"under_roof_fast\": %.6g, \"same_code\": %s}%s",
                   bt_part_names[k], err_fast[k], err_grid[k], err_paper[k], err_occl[k], noise[k],
                   mean_ref[k], mean_fast[k], mean_paper[k], roof_ref[k], roof_ref2[k],
                   roof_fast[k], shared_part(&s, k) ? "true" : "false",
                   (k + 1 < BT_N_PARTS) ? ", " : "");
        }
        printf("}, \"under_roof_pixels\": %lu}\n", (unsigned long)n_roof);
        return 0;
    }
    printf("grotto bench transport: N %dx%d, K %dx%dx%d, M %d, %d SH bands, %d threads\n",
           s.render.floor_grid[0], s.render.floor_grid[1], s.render.volume_grid[0],
           s.render.volume_grid[1], s.render.volume_grid[2], s.render.rays, s.render.sh_bands,
           all);
    if (!acc_only) {
        printf("  precompute   %8.3f s (1 thread)  %8.3f s (%d threads)  paper: 11.42 s\n",
               m_pre1, m_preA, all);
        printf("  frame %dx%d %8.3f s (1 thread)  %8.3f s (%d threads)  paper: 1.484 s\n", fw,
               fh, m_fr1, m_frA, all);
    }
    if (!quick && !acc_only) {
        printf("  table 1, K = 32x32x{2,4,8,16}: %.3f %.3f %.3f %.3f s  paper: 2.266 4.547 "
               "11.42 53.31 s\n",
               table[0], table[1], table[2], table[3]);
    }
    printf("accuracy at %dx%d, reference %d spp (%.2f s; fast %.3f s, sun grid %.3f s):\n", aw,
           ah, spp, t_ref, t_fast, t_grid);
    printf("  %-13s %10s %10s %10s %10s %10s %12s\n", "part", "fast", "sun grid", "paper n^2",
           "paper occl", "ref noise", "mean (ref)");
    for (k = 0; k < BT_N_PARTS; k++) {
        if (shared_part(&s, k)) {
            printf("  %-13s %10s %10s %10.4f %10.4f %10.4f %12.4g\n", bt_part_names[k], "same code",
                   "same code", err_paper[k], err_occl[k], noise[k], mean_ref[k]);
            continue;
        }
        printf("  %-13s %10.4f %10.4f %10.4f %10.4f %10.4f %12.4g\n", bt_part_names[k], err_fast[k],
               err_grid[k], err_paper[k], err_occl[k], noise[k], mean_ref[k]);
    }
    printf("  (relative RMSE over water pixels against the reference of the default model;\n"
           "   'same code': the fast path computes that part as the reference does)\n");
    printf("  under the rock (%lu water pixels with rock straight above): mean, fast / reference\n"
           "  (and a second reference seed / the first, its noise):\n",
           (unsigned long)n_roof);
    for (k = 1; k < BT_N_PARTS && n_roof > 0; k++) {
        printf("    %-13s %12.4g %12.4g   %.3f  (%.3f)\n", bt_part_names[k], roof_fast[k],
               roof_ref[k], (roof_ref[k] > 0.0) ? roof_fast[k] / roof_ref[k] : 0.0,
               (roof_ref[k] > 0.0) ? roof_ref2[k] / roof_ref[k] : 0.0);
    }
    printf("  mean over water pixels, paper's interface / physical (both fast):\n");
    for (k = 1; k < BT_N_PARTS; k++) {
        printf("    %-13s %.3f\n", bt_part_names[k],
               (mean_fast[k] > 0.0) ? mean_paper[k] / mean_fast[k] : 0.0);
    }
    return 0;
}

/* ---- grotto bench paper: the paper's Table 1 and frame beside ours ---- */

void cli_help_bench_paper(void)
{
    printf("usage: grotto bench paper [--runs N] [--json]\n"
           "\n"
           "The paper's settings (demos/paper.ini: 5 m of water, a delta sun, 640x480,\n"
           "N = 32x32 floor points, M = 3072 rays, 16 SH coefficients, 32 steps) timed\n"
           "on this machine beside Kakuta et al.'s Table 1 (Pentium 4 + GeForce 7800):\n"
           "the precompute for K = 32x32x{2, 4, 8, 16} volume points and a 640x480\n"
           "frame (K = 32x32x8), all threads, medians of --runs (default 3), with the\n"
           "ratios paper / grotto and the machine and build used.\n");
}

/* The CPU's model name (Linux), or "unknown". */
static void cpu_model(char *out, size_t n)
{
    FILE *f = fopen("/proc/cpuinfo", "r");
    char line[256];
    snprintf(out, n, "unknown");
    while (f != NULL && fgets(line, sizeof line, f) != NULL) {
        if (strncmp(line, "model name", 10) == 0) {
            char *c = strchr(line, ':');
            size_t l = 0;
            if (c != NULL) {
                c++;
                while (*c == ' ') {
                    c++;
                }
                snprintf(out, n, "%s", c);
                l = strlen(out);
                while (l > 0 && (out[l - 1] == '\n' || out[l - 1] == '\r')) {
                    out[--l] = '\0';
                }
            }
            break;
        }
    }
    if (f != NULL) {
        fclose(f);
    }
}

int cli_bench_paper(int argc, char **argv)
{
    /* Kakuta et al., Table 1 and section 6: 32x32x{2,4,8,16} precompute,
     * and 1.484 s a frame at 640x480 (K = 32x32x8). */
    static const double paper_pre[4] = {2.266, 4.547, 11.42, 53.31};
    static const int layers[4] = {2, 4, 8, 16};
    const double paper_frame = 1.484;
    cli_scene_opts o;
    gr_scene s;
    gr_error err;
    cli_world world;
    int i = 0, json = 0, runs = 3, r = 0, k = 0, all = 1, fw = 640, fh = 480;
    double pre[4][16], fr[16], m_pre[4], m_fr = 0;
    char cpu[160];
    gr_status st = GR_OK;

    memset(&o, 0, sizeof o);
    for (i = 2; i < argc; i++) {
        if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
            cli_help_bench_paper();
            return 0;
        } else if (strcmp(argv[i], "--json") == 0) {
            json = 1;
        } else if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc) {
            if (!cli_parse_int(argv[i + 1], 1, 16, &runs)) {
                return cli_usage("--runs: expected an integer in [1, 16]%s", "");
            }
            i++;
        } else {
            return cli_usage("unknown argument '%s' for bench paper", argv[i]);
        }
    }
    /* demos/paper.ini's settings, on the built-in scene (so the command
     * needs no file) */
    o.sets[o.n_sets++] = "water.depth=5";
    o.sets[o.n_sets++] = "sun.angular_radius=0";
    o.sets[o.n_sets++] = "render.floor_grid=32 32";
    o.sets[o.n_sets++] = "render.volume_grid=32 32 8";
    o.sets[o.n_sets++] = "render.rays=3072";
    o.sets[o.n_sets++] = "render.sh_bands=4";
    o.sets[o.n_sets++] = "render.steps=32";
    st = bt_load(&o, &s, &world, &all, &err);
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }
    for (r = 0; r < runs && st == GR_OK; r++) {
        for (k = 0; k < 4 && st == GR_OK; k++) {
            bt_ctx c;
            memset(&c, 0, sizeof c);
            c.s = s;
            c.s.render.volume_grid[2] = layers[k];
            c.w = world;
            st = bt_setup(&c, 8, 8, all, &pre[k][r], &err);
            bt_free(&c);
        }
        if (st == GR_OK) {
            bt_ctx c;
            gr_shader_pixel *px = (gr_shader_pixel *)malloc(sizeof(gr_shader_pixel) * (size_t)fw * (size_t)fh);
            double t0 = 0;
            memset(&c, 0, sizeof c);
            c.s = s;
            c.w = world;
            st = (px == NULL) ? gr_error_set(&err, GR_ENOMEM, "out of memory")
                              : bt_setup(&c, fw, fh, all, NULL, &err);
            if (st == GR_OK) {
                t0 = cli_now();
                bt_parts(&c, fw, fh, all, px);
                fr[r] = cli_now() - t0;
            }
            free(px);
            bt_free(&c);
        }
    }
    cli_free_world(&world);
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }
    for (k = 0; k < 4; k++) {
        m_pre[k] = bench_median(pre[k], runs);
    }
    m_fr = bench_median(fr, runs);
    cpu_model(cpu, sizeof cpu);
    if (json) {
        printf("{\"bench\": \"paper\", \"threads\": %d, \"runs\": %d, \"cpu\": \"%s\", ", all, runs,
               cpu);
        printf("\"precompute_s\": [%.6g, %.6g, %.6g, %.6g], ", m_pre[0], m_pre[1], m_pre[2], m_pre[3]);
        printf("\"paper_precompute_s\": [%.6g, %.6g, %.6g, %.6g], ", paper_pre[0], paper_pre[1],
               paper_pre[2], paper_pre[3]);
        bench_json_num("frame_s", m_fr, 0);
        bench_json_num("paper_frame_s", paper_frame, 1);
        printf("}\n");
        return 0;
    }
    printf("grotto bench paper: the paper's settings (5 m of water, a delta sun, N 32x32, M 3072,\n"
           "16 SH coefficients, 32 steps), medians of %d runs on %d threads\n", runs, all);
    printf("machine: %s; build: %s, -O%s, OpenMP %s, BVH %s\n", cpu,
#if defined(__clang__)
           "clang " __clang_version__,
#elif defined(__GNUC__)
           "gcc " __VERSION__,
#else
           "a C99 compiler",
#endif
#if defined(__OPTIMIZE__)
           "2+",
#else
           "0",
#endif
           GR_OPENMP ? "on" : "off",
#if defined(GR_SIMD) && GR_SIMD
           "SIMD"
#else
           "portable"
#endif
    );
    printf("  %-32s %12s %12s %10s\n", "", "paper", "grotto", "ratio");
    for (k = 0; k < 4; k++) {
        char lab[64];
        snprintf(lab, sizeof lab, "precompute, K = 32x32x%d", layers[k]);
        printf("  %-32s %10.3f s %10.3f s %9.1fx\n", lab, paper_pre[k], m_pre[k],
               m_pre[k] > 0.0 ? paper_pre[k] / m_pre[k] : 0.0);
    }
    printf("  %-32s %10.3f s %10.3f s %9.1fx\n", "frame 640x480 (K = 32x32x8)", paper_frame, m_fr,
           m_fr > 0.0 ? paper_frame / m_fr : 0.0);
    printf("  (paper: Kakuta et al., Table 1 and section 6, Pentium 4 + GeForce 7800; grotto's\n"
           "   frame is the ray-cast parts of every pixel, as grotto bench transport times it)\n");
    return 0;
}
