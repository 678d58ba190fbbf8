/*
 * test_samples.c - pixels are areas: render.samples = S averages S x S
 * samples per pixel, at the centres of its S x S sub-cells.
 *
 * Checked:
 *  - the ray caster (gr_shader_render_rows) and the G-buffer shader
 *    (gr_shader_shade_gbuffer, from rasterized bands) at S give the bits of the
 *    image S times as wide and as tall rendered at S = 1 and averaged in
 *    S x S blocks here, with the float sum in the library's order (sub-row
 *    outer, sub-column inner, divided by S * S): the samples are that
 *    image's pixels, with its camera rays and its random keys, so nothing
 *    but the order of the sum is left to agree on, and it is the same;
 *  - rows in any order and bands of any whole number of pixel rows give
 *    the same bits; a band that does not start or end on a pixel row
 *    shades only the pixels wholly inside it;
 *  - coverage of a straight edge (the horizon seen by the ray caster, the
 *    edge of a rasterized triangle) through the water mask: a pixel is
 *    exactly k / S^2 for the k sample centres on the water side, counted
 *    here from the exact edge, and that is within 1/(2S) + 1/(2S^2) of
 *    the pixel's area fraction on that side (the bound of any straight
 *    edge: the samples of a sub-column stand for it with an error of at
 *    most half a sub-cell, 1/(2S^2) of area in each of S sub-columns, and
 *    the two sub-columns where the edge leaves the pixel add at most
 *    1/(4S^2) each; an edge along the sample rows comes within 1/(2S^2)
 *    of the bound, so no bound of order 1/S^2 holds for every edge);
 *  - render.samples outside [1, 16] is refused with one message.
 */
#define _POSIX_C_SOURCE 200809L /* posix_memalign */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grotto/raster.h"
#include "grotto/shade.h"
#include "gr_test.h"

/* ---- the built-in grotto, first light ---------------------------------------- */

typedef gr_test_world world;

/* The default scene, with the built-in cave or (cave 0) none. */
static void load(world *w, int cave)
{
    memset(w, 0, sizeof *w);
    gr_scene_default(&w->scene);
    if (!cave) {
        w->scene.cave.builtin = 0;
        w->scene.cave.none = 1;
    }
    gr_test_world_build(w);
}

static void unload(world *w) { gr_test_world_free(w); }

/* A first-light context for a width x height image at s samples a side,
 * its sky light precomputed. */
static void context(world *w, gr_shader *fl, int width, int height, int s)
{
    gr_error err;
    w->scene.render.samples = s;
    assert_int_equal(gr_shader_init(fl, &w->scene, &w->mesh, w->bvh, &w->sky, width, height,
                                w->normals, w->skyvis, &err),
                     GR_OK);
    assert_int_equal(fl->samples, s);
    assert_int_equal(fl->sub.width, s * width);
    assert_int_equal(fl->sub.height, s * height);
    gr_shader_prepare_range(fl, 0, w->mesh.n_verts);
}

static void image(gr_image *img, int width, int height)
{
    size_t i = 0, n = (size_t)3 * (size_t)width * (size_t)height;
    img->width = width;
    img->height = height;
    img->rgb = malloc(sizeof(float) * n);
    assert_non_null(img->rgb);
    for (i = 0; i < n; i++) {
        img->rgb[i] = -12345.0f; /* not a radiance: shows pixels left alone */
    }
}

/* big (s w x s h) averaged in s x s blocks into small (w x h), the float
 * sum in the library's order: sub-row outer, sub-column inner. */
static void box_mean(const gr_image *big, int s, gr_image *small)
{
    int x = 0, y = 0, c = 0, i = 0;
    for (y = 0; y < small->height; y++) {
        for (x = 0; x < small->width; x++) {
            for (c = 0; c < 3; c++) {
                float sum = 0.0f;
                for (i = 0; i < s * s; i++) {
                    size_t X = (size_t)(s * x + i % s), Y = (size_t)(s * y + i / s);
                    float v = big->rgb[3 * (Y * (size_t)big->width + X) + (size_t)c];
                    sum = (i == 0) ? v : sum + v;
                }
                small->rgb[3 * ((size_t)y * (size_t)small->width + (size_t)x) + (size_t)c] =
                    (s == 1) ? sum : sum / (float)(s * s);
            }
        }
    }
}

static void assert_same_image(const gr_image *a, const gr_image *b)
{
    assert_int_equal(a->width, b->width);
    assert_int_equal(a->height, b->height);
    assert_memory_equal(a->rgb, b->rgb, sizeof(float) * 3 * (size_t)a->width * (size_t)a->height);
}

/* ---- S x S samples = the S-times-larger image, averaged --------------------------- */

/* Ray casting at s over w x h, rows in reverse order, against the larger
 * image at S = 1. */
static void raycast_case(world *w, int width, int height, int s, gr_aov aov)
{
    gr_shader fs, fb;
    gr_image small, big, mean;
    int y = 0;
    context(w, &fs, width, height, s);
    context(w, &fb, s * width, s * height, 1);
    fs.aov = fb.aov = aov;
    image(&small, width, height);
    image(&big, s * width, s * height);
    image(&mean, width, height);
    for (y = height - 1; y >= 0; y--) {
        gr_shader_render_rows(&fs, y, y + 1, &small);
    }
    gr_shader_render_rows(&fb, 0, s * height, &big);
    box_mean(&big, s, &mean);
    assert_same_image(&small, &mean);
    free(small.rgb);
    free(big.rgb);
    free(mean.rgb);
}

static void raycast_equals_larger_image(void **state)
{
    world w;
    (void)state;
    load(&w, 1);
    raycast_case(&w, 16, 12, 2, GR_AOV_BEAUTY);
    raycast_case(&w, 16, 12, 3, GR_AOV_BEAUTY);
    raycast_case(&w, 16, 12, 3, GR_AOV_ROCK);
    raycast_case(&w, 4, 3, 16, GR_AOV_BEAUTY);
    unload(&w);
}

/* Draws the cave into g (the sample grid of fl) band by band, bands of
 * rows sample rows, in reverse order if reverse, shading each into img. */
static void raster_render(world *w, const gr_shader *fl, int rows, int reverse, gr_image *img)
{
    gr_raster_frame fr;
    gr_raster_mesh m;
    gr_raster_vertex *xf = malloc(sizeof *xf * w->mesh.n_verts);
    gr_gbuffer gb;
    gr_error err;
    size_t size = gr_gbuffer_size(fl->sub.width, rows);
    void *mem = NULL;
    int n = (fl->sub.height + rows - 1) / rows, k = 0;
    assert_non_null(xf);
    assert_int_equal(posix_memalign(&mem, 16, size), 0);
    assert_int_equal(gr_gbuffer_init(&gb, fl->sub.width, rows, mem, size, &err), GR_OK);
    assert_int_equal(gr_raster_frame_init(&fr, &fl->sub, NULL, &err), GR_OK);
    gr_raster_transform(&fr, w->mesh.verts, w->mesh.n_verts, xf);
    m.mesh = &w->mesh;
    m.normals = fl->normals;
    m.xf = xf;
    m.id_offset = 0;
    m.what = GR_GB_ROCK;
    for (k = 0; k < n; k++) {
        int b = reverse ? (n - 1 - k) : k;
        int y0 = b * rows, y1 = (y0 + rows < fl->sub.height) ? (y0 + rows) : fl->sub.height;
        assert_int_equal(gr_raster_band(&fr, &m, 1, y0, y1, &gb, &err), GR_OK);
        gr_shader_shade_gbuffer(fl, &gb, img);
    }
    free(mem);
    free(xf);
}

static void gbuffer_equals_larger_image(void **state)
{
    world w;
    gr_shader fs, fb;
    gr_image small, again, big, mean;
    const int W = 16, H = 12, S = 3;
    (void)state;
    load(&w, 1);
    context(&w, &fs, W, H, S);
    context(&w, &fb, S * W, S * H, 1);
    image(&small, W, H);
    image(&again, W, H);
    image(&big, S * W, S * H);
    image(&mean, W, H);
    raster_render(&w, &fs, 4 * S, 0, &small); /* bands of 4 pixel rows */
    raster_render(&w, &fs, S, 1, &again);     /* of 1, in reverse order */
    raster_render(&w, &fb, 16, 0, &big);
    box_mean(&big, S, &mean);
    assert_same_image(&small, &mean);
    assert_same_image(&again, &mean);
    free(small.rgb);
    free(again.rgb);
    free(big.rgb);
    free(mean.rgb);
    unload(&w);
}

/* A band of sample rows [4, 13) at S = 3 holds pixel rows 2 and 3 whole
 * (sample rows 6..11) and parts of rows 1 and 4, which it leaves alone. */
static void gbuffer_partial_band(void **state)
{
    world w;
    gr_shader fl;
    gr_raster_frame fr;
    gr_raster_mesh m;
    gr_raster_vertex *xf = NULL;
    gr_gbuffer gb;
    gr_image img, whole;
    gr_error err;
    const int W = 16, H = 12, S = 3;
    size_t size = gr_gbuffer_size(S * W, 9), row = 3 * (size_t)W;
    void *mem = NULL;
    int y = 0;
    (void)state;
    load(&w, 1);
    context(&w, &fl, W, H, S);
    image(&img, W, H);
    image(&whole, W, H);
    raster_render(&w, &fl, S, 0, &whole);
    xf = malloc(sizeof *xf * w.mesh.n_verts);
    assert_non_null(xf);
    assert_int_equal(posix_memalign(&mem, 16, size), 0);
    assert_int_equal(gr_gbuffer_init(&gb, S * W, 9, mem, size, &err), GR_OK);
    assert_int_equal(gr_raster_frame_init(&fr, &fl.sub, NULL, &err), GR_OK);
    gr_raster_transform(&fr, w.mesh.verts, w.mesh.n_verts, xf);
    m.mesh = &w.mesh;
    m.normals = fl.normals;
    m.xf = xf;
    m.id_offset = 0;
    m.what = GR_GB_ROCK;
    assert_int_equal(gr_raster_band(&fr, &m, 1, 4, 13, &gb, &err), GR_OK);
    gr_shader_shade_gbuffer(&fl, &gb, &img);
    for (y = 0; y < H; y++) {
        if (y == 2 || y == 3) {
            assert_memory_equal(&img.rgb[y * row], &whole.rgb[y * row], sizeof(float) * row);
        } else {
            size_t i = 0;
            for (i = 0; i < row; i++) {
                assert_true(img.rgb[y * row + i] == -12345.0f);
            }
        }
    }
    free(mem);
    free(xf);
    free(img.rgb);
    free(whole.rgb);
    unload(&w);
}

/* ---- coverage of a straight edge --------------------------------------------------- */

/* A half-plane a + b x + c y < 0 in image pixels. */
typedef struct half {
    double a, b, c;
} half;

static double side(const half *h, double x, double y)
{
    return h->a + (h->b * x) + (h->c * y);
}

/* Area of the unit pixel (x, y) inside every half-plane of hs (polygon
 * clipping, Sutherland-Hodgman, in double). */
static double area_inside(const half *hs, int n, int x, int y)
{
    double px[16], py[16], qx[16], qy[16], area = 0.0;
    int m = 4, i = 0, k = 0;
    px[0] = x;
    py[0] = y;
    px[1] = x + 1;
    py[1] = y;
    px[2] = x + 1;
    py[2] = y + 1;
    px[3] = x;
    py[3] = y + 1;
    for (k = 0; k < n; k++) {
        int o = 0;
        for (i = 0; i < m; i++) {
            int j = (i + 1) % m;
            double si = side(&hs[k], px[i], py[i]), sj = side(&hs[k], px[j], py[j]);
            if (si < 0.0) {
                qx[o] = px[i];
                qy[o++] = py[i];
            }
            if ((si < 0.0) != (sj < 0.0)) {
                double t = si / (si - sj);
                qx[o] = px[i] + t * (px[j] - px[i]);
                qy[o++] = py[i] + t * (py[j] - py[i]);
            }
        }
        m = o;
        memcpy(px, qx, sizeof px);
        memcpy(py, qy, sizeof py);
    }
    for (i = 0; i < m; i++) {
        int j = (i + 1) % m;
        area += (px[i] * py[j]) - (px[j] * py[i]);
    }
    return fabs(area) / 2.0;
}

/* Does the line of h cross the open unit pixel (x, y)? */
static int crosses(const half *h, int x, int y)
{
    double s0 = side(h, x, y), s1 = side(h, x + 1, y), s2 = side(h, x, y + 1),
           s3 = side(h, x + 1, y + 1);
    double lo = fmin(fmin(s0, s1), fmin(s2, s3)), hi = fmax(fmax(s0, s1), fmax(s2, s3));
    return lo < 0.0 && hi > 0.0;
}

typedef struct coverage {
    int edge_pixels; /* pixels the edge crosses (one edge only) */
    int skipped;     /* pixels with a sample centre too near an edge */
    double max_err, sum_err;
} coverage;

/* Checks img (the water mask at s samples a side) against the region
 * inside all of hs: every pixel is exactly k / s^2, k the sample centres
 * inside, unless a centre lies within margin of an edge (then rounding may
 * decide it, and the pixel is skipped); where one edge crosses the pixel,
 * |k / s^2 - area| <= 1/(2s) + 1/(2s^2). margin: in sample pixels. */
static void check_coverage(const gr_image *img, int s, const half *hs, int n, double margin,
                           coverage *cv)
{
    int x = 0, y = 0, a = 0, b = 0, k = 0;
    double bound = (1.0 / (2.0 * s)) + (1.0 / (2.0 * s * s));
    memset(cv, 0, sizeof *cv);
    for (y = 0; y < img->height; y++) {
        for (x = 0; x < img->width; x++) {
            const float *px = &img->rgb[3 * ((size_t)y * (size_t)img->width + (size_t)x)];
            int inside = 0, near = 0, n_cross = 0;
            float want = 0.0f;
            for (b = 0; b < s; b++) {
                for (a = 0; a < s; a++) {
                    double cx = x + (a + 0.5) / s, cy = y + (b + 0.5) / s;
                    int in = 1;
                    for (k = 0; k < n; k++) {
                        /* side() per sample pixel of distance */
                        double g = sqrt(hs[k].b * hs[k].b + hs[k].c * hs[k].c) / s;
                        double d = side(&hs[k], cx, cy);
                        near |= fabs(d) < margin * g;
                        in &= d < 0.0;
                    }
                    inside += in;
                }
            }
            for (k = 0; k < n; k++) {
                n_cross += crosses(&hs[k], x, y);
            }
            if (near) {
                cv->skipped++;
                continue;
            }
            want = (float)inside / (float)(s * s);
            if (px[0] != want || px[1] != want || px[2] != want) {
                fail_msg("samples %d, pixel (%d, %d): %.9g %.9g %.9g, want %d/%d", s, x, y,
                         (double)px[0], (double)px[1], (double)px[2], inside, s * s);
            }
            if (n_cross == 1) {
                double area = area_inside(hs, n, x, y);
                double e = fabs((double)inside / (s * s) - area);
                if (e > bound + 1e-12) {
                    fail_msg("samples %d, pixel (%d, %d): %d/%d for an area of %.6f: off by "
                             "%.6f, over the bound %.6f",
                             s, x, y, inside, s * s, area, e, bound);
                }
                cv->edge_pixels++;
                cv->sum_err += e;
                cv->max_err = fmax(cv->max_err, e);
            }
        }
    }
}

static void report(const char *what, int s, const coverage *cv)
{
    double bound = (1.0 / (2.0 * s)) + (1.0 / (2.0 * s * s));
    printf("%s, samples %2d: %3d edge pixels (%d skipped), |mean - area| max %.5f, mean %.5f; "
           "bound %.5f\n",
           what, s, cv->edge_pixels, cv->skipped, cv->max_err,
           cv->edge_pixels > 0 ? cv->sum_err / cv->edge_pixels : 0.0, bound);
    /* The edge crosses the image: most of its pixels are checked. */
    assert_true(cv->edge_pixels >= 15);
    assert_true(cv->skipped * 4 <= cv->edge_pixels);
}

static const int sample_counts[] = {1, 2, 3, 4, 5, 8, 16};
#define N_COUNTS ((int)(sizeof sample_counts / sizeof sample_counts[0]))

/* The open sea seen by the ray caster with the camera rolled: the water
 * mask is 1 below the horizon, where the camera ray's d.y < 0, and d.y is
 * affine in the image point, so the horizon is a straight edge. */
static void horizon_coverage(void **state)
{
    world w;
    const int W = 20, H = 15;
    int i = 0;
    (void)state;
    load(&w, 0);
    w.scene.camera.position = gr_v3(0.0f, 2.0f, 0.0f);
    w.scene.camera.look_at = gr_v3(0.0f, 2.4f, -10.0f);
    w.scene.camera.up = gr_test_unit(0.35, 1.0, 0.0);
    w.scene.camera.vfov = 30.0f;
    for (i = 0; i < N_COUNTS; i++) {
        int s = sample_counts[i];
        gr_shader fl;
        gr_image img;
        half h;
        coverage cv;
        context(&w, &fl, W, H, s);
        fl.aov = GR_AOV_WATER_MASK;
        image(&img, W, H);
        gr_shader_render_rows(&fl, 0, H, &img);
        {
            /* d.y of gr_camera_ray at image point (x, y): fwd.y + sx right.y
             * + sy up.y, sx = (2x/W - 1) aspect t, sy = (1 - 2y/H) t. */
            double t = (double)fl.cam.tan_half_h, asp = (double)fl.cam.aspect;
            double ry = (double)fl.cam.right.y, uy = (double)fl.cam.up.y;
            double fy = (double)fl.cam.fwd.y;
            h.b = 2.0 / W * asp * t * ry;
            h.c = -2.0 / H * t * uy;
            h.a = fy - asp * t * ry + t * uy;
        }
        /* d.y changes by at least 2e-6 over a thousandth of a sample
         * pixel (at S = 16), over ten times its float rounding. */
        check_coverage(&img, s, &h, 1, 1e-3, &cv);
        report("horizon (ray cast)", s, &cv);
        free(img.rgb);
    }
    unload(&w);
}

/* A triangle drawn by the rasterizer as water, over a sky-only view (the
 * camera looks up): the water mask is its coverage of the sample centres
 * (centres on an edge, which the top-left rule decides, aside). */
static void triangle_coverage(void **state)
{
    world w;
    const int W = 20, H = 15;
    /* Image points of the corners (outside the image: every pixel the
     * triangle's edges cross is crossed by one edge). */
    const double cx[3] = {-3.31, 23.13, 7.71}, cy[3] = {2.73, 5.93, 40.17};
    int i = 0, k = 0;
    (void)state;
    load(&w, 0);
    w.scene.camera.position = gr_v3(0.0f, 2.0f, 0.0f);
    w.scene.camera.look_at = gr_v3(0.0f, 12.0f, -4.0f);
    w.scene.camera.up = gr_test_unit(0.3, 1.0, 0.0);
    w.scene.camera.vfov = 30.0f;
    for (i = 0; i < N_COUNTS; i++) {
        int s = sample_counts[i];
        gr_shader fl;
        gr_raster_frame fr;
        gr_raster_vertex xf[3];
        gr_raster_mesh m;
        gr_mesh tri;
        gr_vec3 v[3];
        uint32_t idx[3] = {0, 1, 2};
        gr_gbuffer gb;
        gr_image img;
        gr_error err;
        half hs[3];
        coverage cv;
        size_t size = 0;
        void *mem = NULL;
        int y0 = 0, rows = 4 * s;
        context(&w, &fl, W, H, s);
        fl.aov = GR_AOV_WATER_MASK;
        for (k = 0; k < 3; k++) {
            /* The point 6 m along the camera ray of image point k. */
            double t = (double)fl.cam.tan_half_h, asp = (double)fl.cam.aspect, z = 6.0;
            double sx = (2.0 * cx[k] / W - 1.0) * asp * t, sy = (1.0 - 2.0 * cy[k] / H) * t;
            const gr_camera *c = &fl.cam;
            double p[3], f[3], r[3], u[3];
            int j = 0;
            p[0] = (double)c->pos.x, p[1] = (double)c->pos.y, p[2] = (double)c->pos.z;
            f[0] = (double)c->fwd.x, f[1] = (double)c->fwd.y, f[2] = (double)c->fwd.z;
            r[0] = (double)c->right.x, r[1] = (double)c->right.y, r[2] = (double)c->right.z;
            u[0] = (double)c->up.x, u[1] = (double)c->up.y, u[2] = (double)c->up.z;
            for (j = 0; j < 3; j++) {
                p[j] += z * (f[j] + sx * r[j] + sy * u[j]);
            }
            v[k] = gr_v3((float)p[0], (float)p[1], (float)p[2]);
        }
        tri.verts = v;
        tri.idx = idx;
        tri.n_verts = 3;
        tri.n_tris = 1;
        assert_int_equal(gr_raster_frame_init(&fr, &fl.sub, NULL, &err), GR_OK);
        gr_raster_transform(&fr, v, 3, xf);
        for (k = 0; k < 3; k++) {
            /* Edge k -> k + 1 between the corners as drawn (fixed point,
             * 1/256 of a sample pixel; within 1/512 of cx, cy), in image
             * pixels, inside where side() < 0 (the third corner is). */
            int j = (k + 1) % 3, o = (k + 2) % 3;
            double xk = xf[k].fx / (256.0 * s), yk = xf[k].fy / (256.0 * s);
            double xj = xf[j].fx / (256.0 * s), yj = xf[j].fy / (256.0 * s);
            double xo = xf[o].fx / (256.0 * s), yo = xf[o].fy / (256.0 * s);
            assert_int_equal(xf[k].clip, 0);
            assert_true(fabs(xk - cx[k]) < (1.0 / (512.0 * s)) + 1e-4);
            assert_true(fabs(yk - cy[k]) < (1.0 / (512.0 * s)) + 1e-4);
            hs[k].b = yj - yk;
            hs[k].c = -(xj - xk);
            hs[k].a = -(hs[k].b * xk + hs[k].c * yk);
            if (side(&hs[k], xo, yo) > 0.0) {
                hs[k].a = -hs[k].a;
                hs[k].b = -hs[k].b;
                hs[k].c = -hs[k].c;
            }
        }
        m.mesh = &tri;
        m.normals = NULL;
        m.xf = xf;
        m.id_offset = 0;
        m.what = GR_GB_WATER;
        size = gr_gbuffer_size(fl.sub.width, rows);
        assert_int_equal(posix_memalign(&mem, 16, size), 0);
        assert_int_equal(gr_gbuffer_init(&gb, fl.sub.width, rows, mem, size, &err), GR_OK);
        image(&img, W, H);
        for (y0 = 0; y0 < fl.sub.height; y0 += rows) {
            int y1 = (y0 + rows < fl.sub.height) ? (y0 + rows) : fl.sub.height;
            assert_int_equal(gr_raster_band(&fr, &m, 1, y0, y1, &gb, &err), GR_OK);
            gr_shader_shade_gbuffer(&fl, &gb, &img);
        }
        /* The edges are the rasterizer's own (exact in double): only a
         * centre on an edge, which the top-left rule decides, is
         * skipped. */
        check_coverage(&img, s, hs, 3, 1e-9, &cv);
        report("triangle (rasterized)", s, &cv);
        free(mem);
        free(img.rgb);
    }
    unload(&w);
}

/* ---- bad input ---------------------------------------------------------------------- */

static void samples_out_of_range(void **state)
{
    world w;
    gr_shader fl;
    gr_error err;
    (void)state;
    load(&w, 0);
    w.scene.render.samples = 0;
    assert_int_equal(gr_shader_init(&fl, &w.scene, &w.mesh, NULL, &w.sky, 8, 6, w.normals, w.skyvis,
                                &err),
                     GR_EINVAL);
    assert_string_equal(err.msg, "render.samples = 0: out of range [1, 16]");
    w.scene.render.samples = 17;
    assert_int_equal(gr_shader_init(&fl, &w.scene, &w.mesh, NULL, &w.sky, 8, 6, w.normals, w.skyvis,
                                &err),
                     GR_EINVAL);
    assert_string_equal(err.msg, "render.samples = 17: out of range [1, 16]");
    w.scene.render.samples = 16;
    assert_int_equal(gr_shader_init(&fl, &w.scene, &w.mesh, NULL, &w.sky, 200000000, 6, w.normals,
                                w.skyvis, &err),
                     GR_ERANGE);
    assert_string_equal(err.msg, "render.samples = 16: the sample grid of a 200000000 x 6 image "
                                 "is too large");
    unload(&w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(raycast_equals_larger_image),
        cmocka_unit_test(gbuffer_equals_larger_image),
        cmocka_unit_test(gbuffer_partial_band),
        cmocka_unit_test(horizon_coverage),
        cmocka_unit_test(triangle_coverage),
        cmocka_unit_test(samples_out_of_range),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
