/*
 * test_raster.c - the scanline rasterizer (src/raster/raster.c).
 *
 * The fill rule (jittered, randomly wound tessellations of a plane covering
 * the view are covered exactly once, counted with gr_raster_overdraw, also
 * with vertices on pixel centres); no cracks (a fine wavy grid with shared
 * vertices leaves no pixel empty); near-plane and guard-band clipping
 * (triangles through the camera plane and to the horizon cover what ray
 * casting sees); agreement with ray casting at pixel centres (gr_camera_ray
 * + gr_mesh_intersect: the same triangle except within a hair of an edge,
 * position and depth to float precision); z-buffer order and ties
 * independent of submission order; band independence (one band, bands of
 * 1, 7 and 64 rows: the same bytes); binned bands (gr_raster_bin,
 * gr_raster_band_binned) give gr_raster_band's bytes for bands of 1, 7, 16
 * and 64 rows (and binning in two steps, gr_raster_bin_classify of ranges
 * then gr_raster_bin_finish, gives gr_raster_bin's bytes), on the grid and cave and on random triangles through the
 * near plane and off screen, within the size bound; determinism; degenerate, NaN,
 * off-screen and behind-the-camera triangles; normals and the back flag;
 * argument checks. The fast paths must give the reference bits: the
 * transform of a range equals the transform of each vertex alone (the
 * SSE lanes against the scalar loop, on vertices near, behind and far
 * off the camera, huge and not finite); every covered G-buffer pixel
 * equals the documented closed form evaluated here pixel by pixel; the
 * surface grid built by row ranges equals gr_water_grid_build.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grotto/raster.h"
#include "grotto/water.h"
#include "gr_test.h"

/* ---- fixtures ---------------------------------------------------------- */

typedef struct tmesh {
    gr_vec3 *v;
    gr_vec3 *n;
    uint32_t *idx;
    gr_raster_vertex *xf;
    gr_mesh m;
} tmesh;

static void tm_alloc(tmesh *t, uint32_t nv, uint32_t nt)
{
    t->v = calloc(nv ? nv : 1, sizeof *t->v);
    t->n = calloc(nv ? nv : 1, sizeof *t->n);
    t->xf = calloc(nv ? nv : 1, sizeof *t->xf);
    t->idx = calloc(nt ? 3 * (size_t)nt : 1, sizeof *t->idx);
    assert_non_null(t->v);
    assert_non_null(t->n);
    assert_non_null(t->xf);
    assert_non_null(t->idx);
    t->m.verts = t->v;
    t->m.idx = t->idx;
    t->m.n_verts = nv;
    t->m.n_tris = nt;
}

static void tm_free(tmesh *t)
{
    free(t->v);
    free(t->n);
    free(t->xf);
    free(t->idx);
    memset(t, 0, sizeof *t);
}

static gr_raster_mesh tm_submit(tmesh *t, const gr_raster_frame *fr, uint8_t what, uint32_t id_offset,
                                int smooth)
{
    gr_raster_mesh r;
    gr_raster_transform(fr, t->v, t->m.n_verts, t->xf);
    r.mesh = &t->m;
    r.normals = smooth ? t->n : NULL;
    r.xf = t->xf;
    r.id_offset = id_offset;
    r.what = what;
    return r;
}

static void make_camera(gr_camera *cam, gr_raster_frame *fr, gr_vec3 pos, gr_vec3 at, float vfov, int w,
                        int h)
{
    gr_camera_desc d;
    d.position = pos;
    d.look_at = at;
    d.up = gr_v3(0.0f, 1.0f, 0.0f);
    d.vfov = vfov;
    assert_int_equal(gr_camera_init(cam, &d, w, h, NULL), GR_OK);
    assert_int_equal(gr_raster_frame_init(fr, cam, NULL, NULL), GR_OK);
}

typedef struct gbuf {
    void *mem;
    gr_gbuffer gb;
} gbuf;

static void gb_alloc(gbuf *g, int w, int rows)
{
    size_t n = gr_gbuffer_size(w, rows);
    assert_true(n > 0);
    g->mem = malloc(n);
    assert_non_null(g->mem);
    memset(g->mem, 0xa5, n); /* garbage: the band must write everything */
    assert_int_equal(gr_gbuffer_init(&g->gb, w, rows, g->mem, n, NULL), GR_OK);
}

static void gb_free(gbuf *g)
{
    free(g->mem);
    g->mem = NULL;
}

/* A jittered grid of (nx+1) x (ny+1) vertices on the plane at distance dist
 * in front of the camera, spanning ext times the view in each direction;
 * random diagonals and random winding when mix. Interior vertices move by
 * up to jit of a cell in the plane. */
static void plane_grid(tmesh *t, const gr_camera *cam, float dist, float ext, uint32_t nx, uint32_t ny,
                       float jit, int mix)
{
    uint32_t a, b, k = 0;
    double hy = (double)dist * (double)cam->tan_half_h * (double)ext;
    double hx = hy * (double)cam->aspect;
    tm_alloc(t, (nx + 1) * (ny + 1), 2 * nx * ny);
    for (b = 0; b <= ny; b++) {
        for (a = 0; a <= nx; a++) {
            double x = -hx + 2.0 * hx * a / nx, y = -hy + 2.0 * hy * b / ny;
            if (a > 0 && a < nx && b > 0 && b < ny) {
                x += (double)gr_test_rnds() * (double)jit * 2.0 * hx / nx;
                y += (double)gr_test_rnds() * (double)jit * 2.0 * hy / ny;
            }
            t->v[b * (nx + 1) + a] = gr_v3_madd(gr_v3_madd(gr_v3_madd(cam->pos, cam->fwd, dist), cam->right, (float)x),
                                                cam->up, (float)y);
            t->n[b * (nx + 1) + a] = gr_v3_scale(cam->fwd, -1.0f);
        }
    }
    for (b = 0; b < ny; b++) {
        for (a = 0; a < nx; a++) {
            uint32_t p00 = b * (nx + 1) + a, p10 = p00 + 1, p01 = p00 + nx + 1, p11 = p01 + 1;
            uint32_t tri[2][3];
            int c;
            if (mix && gr_test_rnd() < 0.5f) {
                uint32_t t0[3] = {p00, p10, p11}, t1[3] = {p00, p11, p01};
                memcpy(tri[0], t0, sizeof t0);
                memcpy(tri[1], t1, sizeof t1);
            } else {
                uint32_t t0[3] = {p00, p10, p01}, t1[3] = {p10, p11, p01};
                memcpy(tri[0], t0, sizeof t0);
                memcpy(tri[1], t1, sizeof t1);
            }
            for (c = 0; c < 2; c++) {
                if (mix && gr_test_rnd() < 0.5f) {
                    uint32_t s = tri[c][1];
                    tri[c][1] = tri[c][2];
                    tri[c][2] = s;
                }
                t->idx[3 * k] = tri[c][0];
                t->idx[3 * k + 1] = tri[c][1];
                t->idx[3 * k + 2] = tri[c][2];
                k++;
            }
        }
    }
}

/* A water-like grid: n x n cells over x in [x0, x1], z in [z0, z1], small
 * waves, vertex normals. */
static void water_grid(tmesh *t, uint32_t n, float x0, float x1, float z0, float z1)
{
    uint32_t a, b, k = 0;
    gr_mesh m;
    tm_alloc(t, (n + 1) * (n + 1), 2 * n * n);
    for (b = 0; b <= n; b++) {
        for (a = 0; a <= n; a++) {
            float x = x0 + (x1 - x0) * (float)a / (float)n, z = z0 + (z1 - z0) * (float)b / (float)n;
            float y = 0.08f * sinf(0.9f * x + 0.3f * z) + 0.05f * sinf(1.7f * z - 0.4f * x);
            t->v[b * (n + 1) + a] = gr_v3(x, y, z);
        }
    }
    for (b = 0; b < n; b++) {
        for (a = 0; a < n; a++) {
            uint32_t p = b * (n + 1) + a;
            uint32_t tri[6] = {p, p + n + 1, p + 1, p + 1, p + n + 1, p + n + 2};
            memcpy(&t->idx[3 * k], tri, sizeof tri);
            k += 2;
        }
    }
    m = t->m;
    gr_mesh_vertex_normals(&m, t->n);
}

static void cave_mesh(tmesh *t)
{
    uint32_t nv, nt;
    gr_mesh m;
    gr_cave_builtin_counts(&nv, &nt);
    tm_alloc(t, nv, nt);
    gr_cave_builtin_build(t->v, t->idx, &m);
    gr_mesh_vertex_normals(&t->m, t->n);
}

static void default_camera(gr_camera *cam, gr_raster_frame *fr, int w, int h)
{
    make_camera(cam, fr, gr_v3(5.0f, 1.2f, -24.0f), gr_v3(0.0f, 2.5f, 0.0f), 65.0f, w, h);
}

static double dot_d(gr_vec3 a, gr_vec3 b)
{
    return (double)a.x * (double)b.x + (double)a.y * (double)b.y + (double)a.z * (double)b.z;
}

/* Screen position (double) of a world point, by the documented mapping. */
static void project_d(const gr_raster_frame *fr, gr_vec3 p, double *px, double *py, double *z)
{
    gr_vec3 d = gr_v3_sub(p, fr->cam.pos);
    double x = dot_d(d, fr->cam.right), y = dot_d(d, fr->cam.up), zz = dot_d(d, fr->cam.fwd);
    double th = (double)fr->cam.tan_half_h;
    *px = fr->cam.width * 0.5 + fr->cam.width / (2.0 * (double)fr->cam.aspect * th) * x / zz;
    *py = fr->cam.height * 0.5 - fr->cam.height / (2.0 * th) * y / zz;
    *z = zz;
}

static double seg_dist(double px, double py, double ax, double ay, double bx, double by)
{
    double dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy, t;
    if (l2 == 0.0) {
        return hypot(px - ax, py - ay);
    }
    t = ((px - ax) * dx + (py - ay) * dy) / l2;
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    return hypot(px - (ax + t * dx), py - (ay + t * dy));
}

/* Distance in pixels from (px, py) to the nearest edge of triangle k of m,
 * each edge clipped to the near plane first (its visible part). */
static double edge_dist(const gr_raster_frame *fr, const gr_mesh *m, uint32_t k, double px, double py)
{
    double best = 1e30, nearz = (double)fr->near;
    int e;
    for (e = 0; e < 3; e++) {
        gr_vec3 a = m->verts[m->idx[3 * k + e]], b = m->verts[m->idx[3 * k + (e + 1) % 3]];
        double ax, ay, az, bx, by, bz, d;
        project_d(fr, a, &ax, &ay, &az);
        project_d(fr, b, &bx, &by, &bz);
        if (az < nearz && bz < nearz) {
            continue;
        }
        if (az < nearz || bz < nearz) {
            /* Move the end behind the plane to the crossing, in view space. */
            gr_vec3 in = az >= nearz ? a : b, out = az >= nearz ? b : a;
            double zi = az >= nearz ? az : bz, zo = az >= nearz ? bz : az, t = (zi - nearz) / (zi - zo), cz;
            gr_vec3 c = gr_v3((float)((double)in.x + t * ((double)out.x - (double)in.x)),
                              (float)((double)in.y + t * ((double)out.y - (double)in.y)),
                              (float)((double)in.z + t * ((double)out.z - (double)in.z)));
            if (az >= nearz) {
                project_d(fr, c, &bx, &by, &cz);
            } else {
                project_d(fr, c, &ax, &ay, &cz);
            }
        }
        d = seg_dist(px, py, ax, ay, bx, by);
        best = d < best ? d : best;
    }
    return best;
}

/* ---- the fill rule ------------------------------------------------------- */

static void expect_once(const gr_raster_frame *fr, const gr_raster_mesh *rm, int n_meshes)
{
    int w = fr->cam.width, h = fr->cam.height, i, bad = 0;
    uint32_t *cnt = calloc((size_t)w * h, sizeof *cnt);
    assert_non_null(cnt);
    assert_int_equal(gr_raster_overdraw(fr, rm, n_meshes, 0, h, cnt, NULL), GR_OK);
    for (i = 0; i < w * h; i++) {
        if (cnt[i] != 1) {
            if (bad < 5) {
                print_message("pixel (%d, %d) covered %u times\n", i % w, i / w, cnt[i]);
            }
            bad++;
        }
    }
    free(cnt);
    assert_int_equal(bad, 0);
}

static void test_fill_rule_random_tessellation(void **state)
{
    static const struct {
        int w, h;
        uint32_t nx, ny;
        float jit;
    } cases[] = {
        {97, 61, 13, 9, 0.3f},   /* coarse */
        {97, 61, 150, 110, 0.3f}, /* subpixel triangles */
        {64, 48, 64, 48, 0.0f},  /* vertices on pixel corners, edges through centres */
        {128, 96, 41, 37, 0.35f},
        {1, 1, 3, 3, 0.3f},
    };
    size_t c;
    (void)state;
    gr_test_seed(11);
    for (c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        gr_camera cam;
        gr_raster_frame fr;
        tmesh t;
        gr_raster_mesh rm;
        make_camera(&cam, &fr, gr_v3(0.3f, 1.0f, 2.0f), gr_v3(-0.5f, 0.4f, -6.0f), 55.0f, cases[c].w, cases[c].h);
        /* ext 1.0 with jitter 0 puts grid lines exactly on pixel corners
         * (the grid matches the image); 1.2 reaches past the view. */
        plane_grid(&t, &cam, 3.0f, cases[c].jit == 0.0f ? 1.0f : 1.2f, cases[c].nx, cases[c].ny, cases[c].jit, 1);
        rm = tm_submit(&t, &fr, GR_GB_ROCK, 0, 0);
        expect_once(&fr, &rm, 1);
        tm_free(&t);
    }
}

/* Vertices exactly on pixel centres: a grid of 2 x 2 pixel cells offset by
 * half a pixel, whose vertices project (after rounding) onto centres; fans of
 * triangles meet there and exactly one must own each centre. */
static void test_fill_rule_vertices_on_centres(void **state)
{
    gr_camera cam;
    gr_raster_frame fr;
    tmesh t;
    gr_raster_mesh rm;
    const int W = 40, H = 30;
    uint32_t nx = W / 2 + 2, ny = H / 2 + 2, a, b, k = 0;
    (void)state;
    make_camera(&cam, &fr, gr_v3(0.0f, 0.0f, 0.0f), gr_v3(0.0f, 0.0f, -1.0f), 60.0f, W, H);
    tm_alloc(&t, (nx + 1) * (ny + 1), 4 * nx * ny);
    t.m.n_verts = (nx + 1) * (ny + 1) + nx * ny;
    free(t.v);
    free(t.xf);
    t.v = calloc(t.m.n_verts, sizeof *t.v);
    t.xf = calloc(t.m.n_verts, sizeof *t.xf);
    t.m.verts = t.v;
    for (b = 0; b <= ny; b++) {
        for (a = 0; a <= nx; a++) {
            /* Pixel centre (2a - 1.5, 2b - 1.5) at depth 2 (one beyond the
             * image on each side). */
            gr_ray r = gr_camera_ray(&cam, 2.0f * (float)a - 1.5f, 2.0f * (float)b - 1.5f);
            t.v[b * (nx + 1) + a] = gr_v3_scale(r.dir, 2.0f / -r.dir.z);
        }
    }
    /* A centre vertex per cell: a fan of four triangles around it. */
    for (b = 0; b < ny; b++) {
        for (a = 0; a < nx; a++) {
            uint32_t p = b * (nx + 1) + a, q[4] = {p, p + 1, p + nx + 2, p + nx + 1};
            uint32_t c = (nx + 1) * (ny + 1) + b * nx + a;
            int e;
            gr_ray r = gr_camera_ray(&cam, 2.0f * (float)a - 0.5f, 2.0f * (float)b - 0.5f);
            t.v[c] = gr_v3_scale(r.dir, 2.0f / -r.dir.z);
            for (e = 0; e < 4; e++) {
                t.idx[3 * k] = c;
                t.idx[3 * k + 1] = q[e];
                t.idx[3 * k + 2] = q[(e + 1) % 4];
                k++;
            }
        }
    }
    t.m.n_tris = k;
    rm = tm_submit(&t, &fr, GR_GB_ROCK, 0, 0);
    /* Most vertices landed exactly on a centre. */
    {
        uint32_t v, on = 0;
        for (v = 0; v < t.m.n_verts; v++) {
            if (t.xf[v].clip == 0 && (t.xf[v].fx & 255) == 128 && (t.xf[v].fy & 255) == 128) {
                on++;
            }
        }
        assert_true(on > t.m.n_verts / 2);
    }
    expect_once(&fr, &rm, 1);
    tm_free(&t);
}

/* ---- cracks ------------------------------------------------------------------ */

static void test_no_cracks_fine_grid(void **state)
{
    gr_camera cam;
    gr_raster_frame fr;
    tmesh t;
    gr_raster_mesh rm;
    gbuf g;
    const int W = 160, H = 120;
    uint32_t a, b;
    int i, empty = 0;
    (void)state;
    make_camera(&cam, &fr, gr_v3(0.0f, 0.0f, 0.0f), gr_v3(0.2f, -0.1f, -1.0f), 70.0f, W, H);
    gr_test_seed(5);
    plane_grid(&t, &cam, 4.0f, 1.3f, 300, 230, 0.25f, 1);
    /* Make it wavy (shared vertices move together). */
    for (b = 0; b <= 230; b++) {
        for (a = 0; a <= 300; a++) {
            gr_vec3 *p = &t.v[b * 301 + a];
            *p = gr_v3_madd(*p, cam.fwd, 0.15f * sinf(0.05f * (float)a) * cosf(0.07f * (float)b));
        }
    }
    rm = tm_submit(&t, &fr, GR_GB_WATER, 100, 0);
    gb_alloc(&g, W, H);
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, H, &g.gb, NULL), GR_OK);
    for (i = 0; i < W * H; i++) {
        if (g.gb.what[i] != GR_GB_WATER) {
            empty++;
        } else {
            assert_true(g.gb.id[i] >= 100 && g.gb.id[i] < 100 + t.m.n_tris);
        }
    }
    assert_int_equal(empty, 0);
    gb_free(&g);
    tm_free(&t);
}

/* ---- ray casting ---------------------------------------------------------- */

typedef struct cmp_stats {
    int covered, edge_mismatch, bad;
    double max_pos_rel, max_depth_rel;
} cmp_stats;

/* Rasterizes mesh t (ids = triangle indices) and compares every pixel with
 * the closest hit of the ray through its centre. Coverage or id may differ
 * only within edge_tol pixels of an edge of one of the triangles involved,
 * or where the two hits are at the same depth (to 1e-5, intersecting
 * triangles). Position and depth are compared where both hit the same. */
static cmp_stats compare_raycast(const gr_raster_frame *fr, tmesh *t, double edge_tol, int check_attr)
{
    const int W = fr->cam.width, H = fr->cam.height;
    gr_raster_mesh rm = tm_submit(t, fr, GR_GB_ROCK, 0, 0);
    gbuf g;
    cmp_stats s;
    int i, j;
    memset(&s, 0, sizeof s);
    gb_alloc(&g, W, H);
    assert_int_equal(gr_raster_band(fr, &rm, 1, 0, H, &g.gb, NULL), GR_OK);
    for (j = 0; j < H; j++) {
        for (i = 0; i < W; i++) {
            size_t p = (size_t)j * W + i;
            double px = i + 0.5, py = j + 0.5;
            gr_ray r = gr_camera_ray(&fr->cam, (float)px, (float)py);
            gr_hit h;
            int hit;
            r.tmin = 0.0f;
            hit = gr_mesh_intersect(&t->m, &r, &h);
            /* The rasterizer clips at the near plane; so does the oracle. */
            if (hit && (double)h.t * (double)gr_v3_dot(r.dir, fr->cam.fwd) < (double)fr->near) {
                hit = 0;
            }
            if (g.gb.what[p] != GR_GB_NONE) {
                s.covered++;
            }
            if ((g.gb.what[p] != GR_GB_NONE) != hit || (hit && g.gb.id[p] != h.prim)) {
                double d = 1e30;
                if (g.gb.what[p] != GR_GB_NONE) {
                    d = fmin(d, edge_dist(fr, &t->m, g.gb.id[p], px, py));
                }
                if (hit) {
                    d = fmin(d, edge_dist(fr, &t->m, h.prim, px, py));
                }
                if (d <= edge_tol) {
                    s.edge_mismatch++;
                } else if (hit && g.gb.what[p] != GR_GB_NONE
                           && fabs((double)g.gb.depth[p] - (double)h.t * (double)gr_v3_dot(r.dir, fr->cam.fwd))
                                  <= 1e-5 * (double)g.gb.depth[p]) {
                    s.edge_mismatch++;
                } else {
                    if (s.bad < 5) {
                        print_message("pixel (%d, %d): raster %u id %u, ray %d id %u, edge %g px\n", i, j,
                                      g.gb.what[p], g.gb.id[p], hit, hit ? h.prim : 0, d);
                    }
                    s.bad++;
                }
                continue;
            }
            if (hit && check_attr) {
                gr_vec3 pc = gr_v3_madd(r.org, r.dir, h.t);
                gr_vec3 pr = g.gb.pos[p];
                double dist = (double)h.t, e, dz;
                double zc = (double)h.t * (double)gr_v3_dot(r.dir, fr->cam.fwd);
                e = sqrt(pow((double)pr.x - (double)pc.x, 2) + pow((double)pr.y - (double)pc.y, 2)
                         + pow((double)pr.z - (double)pc.z, 2));
                e /= dist + sqrt((double)gr_v3_dot(pc, pc));
                dz = fabs((double)g.gb.depth[p] - zc) / zc;
                s.max_pos_rel = fmax(s.max_pos_rel, e);
                s.max_depth_rel = fmax(s.max_depth_rel, dz);
                /* The barycentrics name the same point. */
                gr_test_assert_near((double)g.gb.u[p], (double)h.u, 1e-3);
                gr_test_assert_near((double)g.gb.v[p], (double)h.v, 1e-3);
            }
        }
    }
    gb_free(&g);
    return s;
}

static void test_agrees_with_raycast(void **state)
{
    gr_camera cam;
    gr_raster_frame fr;
    tmesh t;
    cmp_stats s;
    uint32_t k;
    (void)state;
    /* 60 random, mutually intersecting triangles in front of a tilted
     * camera. */
    make_camera(&cam, &fr, gr_v3(1.0f, 2.0f, 3.0f), gr_v3(0.0f, 0.5f, -5.0f), 60.0f, 128, 96);
    gr_test_seed(77);
    tm_alloc(&t, 180, 60);
    for (k = 0; k < 60; k++) {
        /* One random number a statement: argument order is unspecified,
         * and the geometry must be the same with every compiler. */
        float df = 3.0f + 12.0f * gr_test_rnd(), dr = 6.0f * gr_test_rnds(), du = 4.0f * gr_test_rnds();
        gr_vec3 c = gr_v3_madd(gr_v3_madd(gr_v3_madd(cam.pos, cam.fwd, df), cam.right, dr), cam.up, du);
        int e;
        for (e = 0; e < 3; e++) {
            float ox = 2.5f * gr_test_rnds(), oy = 2.5f * gr_test_rnds(), oz = 2.5f * gr_test_rnds();
            t.v[3 * k + e] = gr_v3_add(c, gr_v3(ox, oy, oz));
            t.idx[3 * k + e] = 3 * k + e;
        }
    }
    s = compare_raycast(&fr, &t, 0.01, 1);
    print_message("random triangles: %d covered, %d at edges, max position error %g, depth %g (relative)\n",
                  s.covered, s.edge_mismatch, s.max_pos_rel, s.max_depth_rel);
    assert_int_equal(s.bad, 0);
    assert_true(s.covered > 3000);
    assert_true(s.edge_mismatch < s.covered / 100);
    assert_true(s.max_pos_rel < 1e-5);
    assert_true(s.max_depth_rel < 1e-5);
    tm_free(&t);
}

/* The water grid seen by the default camera: grazing angles far away,
 * triangles below a pixel, and near-plane clipping under the camera. */
static void test_agrees_with_raycast_water(void **state)
{
    gr_camera cam;
    gr_raster_frame fr;
    tmesh t;
    cmp_stats s;
    (void)state;
    default_camera(&cam, &fr, 160, 120);
    water_grid(&t, 64, -15.0f, 15.0f, -57.0f, 0.0f);
    s = compare_raycast(&fr, &t, 0.01, 1);
    print_message("water grid: %d covered, %d at edges, max position error %g, depth %g (relative)\n", s.covered,
                  s.edge_mismatch, s.max_pos_rel, s.max_depth_rel);
    assert_int_equal(s.bad, 0);
    assert_true(s.covered > 5000);
    assert_true(s.max_pos_rel < 1e-5);
    assert_true(s.max_depth_rel < 1e-4); /* depth along a grazing ray */
    tm_free(&t);
}

/* ---- clipping ----------------------------------------------------------------- */

static void test_near_plane_clipping(void **state)
{
    gr_camera cam;
    gr_raster_frame fr;
    tmesh t;
    cmp_stats s;
    (void)state;
    make_camera(&cam, &fr, gr_v3(0.0f, 0.0f, 0.0f), gr_v3(0.0f, 0.0f, -1.0f), 60.0f, 120, 90);
    tm_alloc(&t, 9, 3);
    /* A floor running from behind the camera to far ahead (one vertex
     * behind, two in front), a wall crossing the camera plane from the side
     * (two behind), and a triangle wholly behind (dropped). */
    t.v[0] = gr_v3(-3.0f, -1.0f, 4.0f);
    t.v[1] = gr_v3(3.0f, -1.5f, -30.0f);
    t.v[2] = gr_v3(-4.0f, -1.0f, -25.0f);
    t.v[3] = gr_v3(1.0f, 3.0f, 2.0f);
    t.v[4] = gr_v3(1.5f, -3.0f, 3.0f);
    t.v[5] = gr_v3(0.5f, 0.5f, -6.0f);
    t.v[6] = gr_v3(-1.0f, 0.0f, 1.0f);
    t.v[7] = gr_v3(1.0f, 0.0f, 1.0f);
    t.v[8] = gr_v3(0.0f, 1.0f, 2.0f);
    {
        uint32_t ix[9] = {0, 1, 2, 3, 4, 5, 6, 8, 7};
        memcpy(t.idx, ix, sizeof ix);
    }
    s = compare_raycast(&fr, &t, 0.01, 0);
    print_message("near clipping: %d covered, %d at edges\n", s.covered, s.edge_mismatch);
    assert_int_equal(s.bad, 0);
    assert_true(s.covered > 1500);
    tm_free(&t);
}

/* The ray parameter where r meets the plane of triangle k, in double. */
static double ray_plane_d(const gr_mesh *m, uint32_t k, gr_ray r)
{
    double a[3], b[3], c[3], n[3], o[3], d[3];
    int i;
    for (i = 0; i < 3; i++) {
        a[i] = (double)(&m->verts[m->idx[3 * k]].x)[i];
        b[i] = (double)(&m->verts[m->idx[3 * k + 1]].x)[i] - a[i];
        c[i] = (double)(&m->verts[m->idx[3 * k + 2]].x)[i] - a[i];
        o[i] = (double)(&r.org.x)[i];
        d[i] = (double)(&r.dir.x)[i];
    }
    n[0] = b[1] * c[2] - b[2] * c[1];
    n[1] = b[2] * c[0] - b[0] * c[2];
    n[2] = b[0] * c[1] - b[1] * c[0];
    return ((a[0] - o[0]) * n[0] + (a[1] - o[1]) * n[1] + (a[2] - o[2]) * n[2])
           / (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]);
}

/* Huge triangles reaching past the guard band (2^17 px): a floor to the
 * horizon and a triangle through the camera plane at the side. Compare
 * coverage with ray casting, and then positions away from the horizon. */
static void test_guard_band_clipping(void **state)
{
    gr_camera cam;
    gr_raster_frame fr;
    tmesh t;
    gr_raster_mesh rm;
    gbuf g;
    int i, j, n = 0, bad = 0;
    double maxe = 0.0;
    (void)state;
    make_camera(&cam, &fr, gr_v3(0.0f, 1.0f, 0.0f), gr_v3(0.0f, 0.8f, -1.0f), 70.0f, 100, 80);
    tm_alloc(&t, 6, 2);
    t.v[0] = gr_v3(-1.0e5f, 0.0f, 10.0f);
    t.v[1] = gr_v3(1.0e5f, 0.0f, 10.0f);
    t.v[2] = gr_v3(0.0f, 0.0f, -1.0e5f);
    t.v[3] = gr_v3(-3.0f, 1.0e4f, 0.001f);
    t.v[4] = gr_v3(-3.0f, -0.5f, -20.0f);
    t.v[5] = gr_v3(-1.0e4f, -0.5f, -0.002f);
    {
        uint32_t ix[6] = {0, 1, 2, 3, 4, 5};
        memcpy(t.idx, ix, sizeof ix);
    }
    rm = tm_submit(&t, &fr, GR_GB_ROCK, 0, 0);
    /* Behind the camera; and in front but far beyond the guard band. */
    assert_true((t.xf[0].clip & 1u) != 0 && (t.xf[3].clip & 1u) != 0);
    assert_true((t.xf[5].clip & 2u) != 0);
    gb_alloc(&g, 100, 80);
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, 80, &g.gb, NULL), GR_OK);
    for (j = 0; j < 80; j++) {
        for (i = 0; i < 100; i++) {
            size_t p = (size_t)j * 100 + i;
            gr_ray r = gr_camera_ray(&cam, (float)i + 0.5f, (float)j + 0.5f);
            gr_hit h;
            int hit = gr_mesh_intersect(&t.m, &r, &h);
            if (g.gb.what[p] != GR_GB_NONE) {
                n++;
            }
            if ((g.gb.what[p] != GR_GB_NONE) != hit || (hit && h.prim != g.gb.id[p])) {
                bad++;
                continue;
            }
            if (hit) {
                /* Against the plane intersection in double: float vertex
                 * data 1e5 m away fix the plane only to about 1e-7 of that. */
                double tr = ray_plane_d(&t.m, h.prim, r), e = 0.0;
                int c;
                for (c = 0; c < 3; c++) {
                    double want = (double)(&r.org.x)[c] + tr * (double)(&r.dir.x)[c];
                    e = fmax(e, fabs((double)(&g.gb.pos[p].x)[c] - want));
                }
                assert_true(e < 1e-6 * 2e5);
                if (tr < 30.0) {
                    maxe = fmax(maxe, e);
                }
            }
        }
    }
    print_message("guard band: %d covered, %d differ from ray casting, position error %g m\n", n, bad, maxe);
    assert_true(n > 3000);
    /* Pixels along the horizon and the huge triangles' edges may differ. */
    assert_true(bad <= 100);
    gb_free(&g);
    tm_free(&t);
}

/* ---- z-buffer -------------------------------------------------------------------- */

static void test_zbuffer_order(void **state)
{
    gr_camera cam;
    gr_raster_frame fr;
    tmesh a, b;
    gr_raster_mesh rm[2], rr[2];
    gbuf g1, g2;
    const int W = 64, H = 48;
    int i, nearer = 0;
    (void)state;
    make_camera(&cam, &fr, gr_v3(0.0f, 0.0f, 0.0f), gr_v3(0.0f, 0.0f, -1.0f), 60.0f, W, H);
    /* a: far, big; b: nearer, smaller, overlapping the middle; plus in a
     * a coplanar twin of b's triangle (same vertices) to test ties. */
    tm_alloc(&a, 6, 2);
    tm_alloc(&b, 3, 1);
    a.v[0] = gr_v3(-5.0f, -5.0f, -8.0f);
    a.v[1] = gr_v3(5.0f, -5.0f, -8.0f);
    a.v[2] = gr_v3(0.0f, 5.0f, -8.0f);
    b.v[0] = gr_v3(-1.0f, -1.0f, -4.0f);
    b.v[1] = gr_v3(1.0f, -1.0f, -4.0f);
    b.v[2] = gr_v3(0.0f, 1.5f, -3.5f);
    a.v[3] = b.v[0];
    a.v[4] = b.v[2];
    a.v[5] = b.v[1];
    {
        uint32_t ia[6] = {0, 1, 2, 3, 4, 5}, ib[3] = {0, 1, 2};
        memcpy(a.idx, ia, sizeof ia);
        memcpy(b.idx, ib, sizeof ib);
    }
    /* Ids: a's triangles 10, 11; b's 5: b's twin (id 5) beats a's (id 11)
     * on the exact tie; both beat a's far triangle. */
    rm[0] = tm_submit(&a, &fr, GR_GB_ROCK, 10, 0);
    rm[1] = tm_submit(&b, &fr, GR_GB_ROCK, 5, 0);
    rr[0] = rm[1];
    rr[1] = rm[0];
    gb_alloc(&g1, W, H);
    gb_alloc(&g2, W, H);
    assert_int_equal(gr_raster_band(&fr, rm, 2, 0, H, &g1.gb, NULL), GR_OK);
    assert_int_equal(gr_raster_band(&fr, rr, 2, 0, H, &g2.gb, NULL), GR_OK);
    for (i = 0; i < W * H; i++) {
        /* Everything but the mesh index is the same in either order. */
        assert_int_equal(g1.gb.id[i], g2.gb.id[i]);
        assert_memory_equal(&g1.gb.depth[i], &g2.gb.depth[i], sizeof(float));
        assert_memory_equal(&g1.gb.pos[i], &g2.gb.pos[i], sizeof(gr_vec3));
        assert_memory_equal(&g1.gb.nrm[i], &g2.gb.nrm[i], sizeof(gr_vec3));
        assert_int_equal(g1.gb.flags[i], g2.gb.flags[i]);
        assert_true(g1.gb.id[i] != 11u); /* the twin never wins its tie */
        if (g1.gb.id[i] == 5u) {
            nearer++;
            assert_true(g1.gb.depth[i] < 4.01f);
            assert_int_equal(g1.gb.mesh[i], 1);
            assert_int_equal(g2.gb.mesh[i], 0);
        } else if (g1.gb.what[i] != GR_GB_NONE) {
            assert_int_equal(g1.gb.id[i], 10u);
            gr_test_assert_near((double)g1.gb.depth[i], 8.0, 1e-5);
        }
    }
    assert_true(nearer > 100);
    /* With only a (the twin wins over the far triangle by depth). */
    assert_int_equal(gr_raster_band(&fr, rm, 1, 0, H, &g1.gb, NULL), GR_OK);
    for (i = 0; i < W * H; i++) {
        if (g2.gb.id[i] == 5u) {
            assert_int_equal(g1.gb.id[i], 11u);
        }
    }
    /* Ties between whats: the lower what wins over a lower id. */
    rm[0].what = 1;
    rm[1].what = 2;
    assert_int_equal(gr_raster_band(&fr, rm, 2, 0, H, &g1.gb, NULL), GR_OK);
    for (i = 0; i < W * H; i++) {
        if (g2.gb.id[i] == 5u) {
            assert_int_equal(g1.gb.id[i], 11u);
            assert_int_equal(g1.gb.what[i], 1);
        }
    }
    gb_free(&g1);
    gb_free(&g2);
    tm_free(&a);
    tm_free(&b);
}

/* ---- bands and determinism ------------------------------------------------- */

typedef struct scene {
    gr_camera cam;
    gr_raster_frame fr;
    tmesh water, cave;
    gr_raster_mesh rm[2];
} scene;

static void scene_build(scene *s, int w, int h, uint32_t grid)
{
    default_camera(&s->cam, &s->fr, w, h);
    water_grid(&s->water, grid, -15.0f, 15.0f, -57.0f, 0.0f);
    cave_mesh(&s->cave);
    s->rm[0] = tm_submit(&s->water, &s->fr, GR_GB_WATER, 0, 1);
    s->rm[1] = tm_submit(&s->cave, &s->fr, GR_GB_ROCK, s->water.m.n_tris, 0);
}

static void scene_free(scene *s)
{
    tm_free(&s->water);
    tm_free(&s->cave);
}

/* The whole frame in bands of `rows` rows, copied into one image-sized
 * G-buffer's arrays (whole image) for comparison. */
static void render_bands(const scene *s, int rows, gbuf *whole)
{
    const int W = s->cam.width, H = s->cam.height;
    gbuf g;
    int y;
    gb_alloc(&g, W, rows);
    for (y = 0; y < H; y += rows) {
        int y1 = y + rows > H ? H : y + rows;
        size_t o = (size_t)y * W, n = (size_t)(y1 - y) * W;
        assert_int_equal(gr_raster_band(&s->fr, s->rm, 2, y, y1, &g.gb, NULL), GR_OK);
        assert_int_equal(g.gb.y0, y);
        assert_int_equal(g.gb.y1, y1);
        memcpy(whole->gb.pos + o, g.gb.pos, n * sizeof(gr_vec3));
        memcpy(whole->gb.nrm + o, g.gb.nrm, n * sizeof(gr_vec3));
        memcpy(whole->gb.depth + o, g.gb.depth, n * sizeof(float));
        memcpy(whole->gb.u + o, g.gb.u, n * sizeof(float));
        memcpy(whole->gb.v + o, g.gb.v, n * sizeof(float));
        memcpy(whole->gb.id + o, g.gb.id, n * sizeof(uint32_t));
        memcpy(whole->gb.what + o, g.gb.what, n);
        memcpy(whole->gb.flags + o, g.gb.flags, n);
        memcpy(whole->gb.mesh + o, g.gb.mesh, n * sizeof(uint16_t));
    }
    gb_free(&g);
}

static void expect_same(const gbuf *a, const gbuf *b, int n)
{
    assert_memory_equal(a->gb.pos, b->gb.pos, (size_t)n * sizeof(gr_vec3));
    assert_memory_equal(a->gb.nrm, b->gb.nrm, (size_t)n * sizeof(gr_vec3));
    assert_memory_equal(a->gb.depth, b->gb.depth, (size_t)n * sizeof(float));
    assert_memory_equal(a->gb.u, b->gb.u, (size_t)n * sizeof(float));
    assert_memory_equal(a->gb.v, b->gb.v, (size_t)n * sizeof(float));
    assert_memory_equal(a->gb.id, b->gb.id, (size_t)n * sizeof(uint32_t));
    assert_memory_equal(a->gb.what, b->gb.what, (size_t)n);
    assert_memory_equal(a->gb.flags, b->gb.flags, (size_t)n);
    assert_memory_equal(a->gb.mesh, b->gb.mesh, (size_t)n * sizeof(uint16_t));
}

static void test_bands_and_determinism(void **state)
{
    scene s;
    gbuf one, again, banded;
    const int W = 320, H = 240;
    static const int rows[] = {1, 7, 64};
    int n_water = 0, n_rock = 0, n_none = 0, i;
    size_t r;
    (void)state;
    scene_build(&s, W, H, 256);
    gb_alloc(&one, W, H);
    gb_alloc(&again, W, H);
    gb_alloc(&banded, W, H);
    assert_int_equal(gr_raster_band(&s.fr, s.rm, 2, 0, H, &one.gb, NULL), GR_OK);
    assert_int_equal(gr_raster_band(&s.fr, s.rm, 2, 0, H, &again.gb, NULL), GR_OK);
    expect_same(&one, &again, W * H);
    for (r = 0; r < sizeof rows / sizeof rows[0]; r++) {
        render_bands(&s, rows[r], &banded);
        expect_same(&one, &banded, W * H);
    }
    for (i = 0; i < W * H; i++) {
        n_water += one.gb.what[i] == GR_GB_WATER;
        n_rock += one.gb.what[i] == GR_GB_ROCK;
        n_none += one.gb.what[i] == GR_GB_NONE;
        if (one.gb.what[i] != GR_GB_NONE) {
            double l = sqrt((double)gr_v3_dot(one.gb.nrm[i], one.gb.nrm[i]));
            gr_test_assert_near(l, 1.0, 1e-5);
            assert_true(one.gb.depth[i] >= s.fr.near);
        } else {
            assert_true(isinf(one.gb.depth[i]));
            assert_int_equal(one.gb.id[i], GR_GB_NO_ID);
        }
    }
    print_message("default view %dx%d: water %d, rock %d, nothing %d pixels\n", W, H, n_water, n_rock, n_none);
    assert_true(n_water > W * H / 10);
    assert_true(n_rock > W * H / 10);
    gb_free(&one);
    gb_free(&again);
    gb_free(&banded);
    scene_free(&s);
}

/* ---- per-frame binning ------------------------------------------------------ */

/* Bins the frame of (fr, rm) in bands of rows rows (exactly the queried
 * size, garbage-filled, and one byte short must fail), then draws every
 * band binned and unbinned and expects the same bytes. */
static void expect_binned_same(const gr_raster_frame *fr, const gr_raster_mesh *rm, int n_meshes,
                               int rows)
{
    const int W = fr->cam.width, H = fr->cam.height;
    uint64_t n_tris = 0;
    size_t size;
    uint32_t *mem;
    gr_raster_bins bins;
    gbuf a, b;
    int k, band, n_bands = (H + rows - 1) / rows;
    for (k = 0; k < n_meshes; k++) {
        n_tris += rm[k].mesh->n_tris;
    }
    size = gr_raster_bin_size(H, rows, n_meshes, n_tris);
    assert_true(size > 0);
    /* The bound: the offsets of every cell, two entries and a scratch code
     * a triangle. */
    assert_int_equal(size, 4u * ((size_t)(n_bands + 1) * (size_t)n_meshes + 1u) + 12u * (size_t)n_tris);
    mem = malloc(size);
    assert_non_null(mem);
    memset(mem, 0xa5, size);
    assert_int_equal(gr_raster_bin(fr, rm, n_meshes, rows, mem, size - 1u, &bins, NULL), GR_EINVAL);
    {
        /* In two steps (classify ranges in any order, then finish), as
         * threads do: the same bytes as gr_raster_bin. */
        uint32_t *mem2 = malloc(size);
        gr_raster_bins bins2;
        const uint64_t cut1 = n_tris / 3u, cut2 = (2u * n_tris) / 3u + 1u;
        size_t used;
        assert_non_null(mem2);
        memset(mem2, 0x5a, size);
        assert_int_equal(gr_raster_bin_classify(fr, rm, n_meshes, rows, mem2, size, cut2, n_tris - cut2, NULL),
                         GR_OK);
        assert_int_equal(gr_raster_bin_classify(fr, rm, n_meshes, rows, mem2, size, 0, cut1, NULL), GR_OK);
        assert_int_equal(gr_raster_bin_classify(fr, rm, n_meshes, rows, mem2, size, cut1, cut2 - cut1, NULL),
                         GR_OK);
        assert_int_equal(gr_raster_bin_classify(fr, rm, n_meshes, rows, mem2, size, n_tris, 1, NULL),
                         GR_EINVAL);
        assert_int_equal(gr_raster_bin_classify(fr, rm, n_meshes, rows, mem2, size - 1u, 0, 1, NULL),
                         GR_EINVAL);
        assert_int_equal(gr_raster_bin_finish(fr, rm, n_meshes, rows, mem2, size, NULL, NULL), GR_EINVAL);
        assert_int_equal(gr_raster_bin_finish(fr, rm, n_meshes, rows, mem2, size, &bins2, NULL), GR_OK);
        assert_int_equal(gr_raster_bin(fr, rm, n_meshes, rows, mem, size, &bins, NULL), GR_OK);
        assert_int_equal(bins2.n_entries, bins.n_entries);
        assert_int_equal(bins2.n_bands, bins.n_bands);
        used = (size_t)((const char *)(bins.tri__private + bins.n_entries) - (const char *)bins.off__private);
        assert_memory_equal(bins2.off__private, bins.off__private, used);
        /* Codes never written (garbage) give some bins, but nothing out of
         * bounds: finish alone on fresh garbage. */
        memset(mem2, 0x7b, size);
        assert_int_equal(gr_raster_bin_finish(fr, rm, n_meshes, rows, mem2, size, &bins2, NULL), GR_OK);
        assert_true((uint64_t)bins2.n_entries <= 2u * n_tris);
        free(mem2);
    }
    assert_int_equal(bins.n_bands, n_bands);
    assert_int_equal(bins.band_rows, rows);
    assert_true((uint64_t)bins.n_entries <= 2u * n_tris);
    print_message("bins of %d rows: %u entries for %u triangles\n", rows, bins.n_entries,
                  (unsigned)n_tris);
    gb_alloc(&a, W, rows);
    gb_alloc(&b, W, rows);
    for (band = 0; band < n_bands; band++) {
        int y0 = band * rows, y1 = y0 + rows > H ? H : y0 + rows;
        assert_int_equal(gr_raster_band(fr, rm, n_meshes, y0, y1, &a.gb, NULL), GR_OK);
        assert_int_equal(gr_raster_band_binned(fr, rm, n_meshes, &bins, band, &b.gb, NULL), GR_OK);
        assert_int_equal(b.gb.y0, y0);
        assert_int_equal(b.gb.y1, y1);
        expect_same(&a, &b, (y1 - y0) * W);
    }
    assert_int_equal(gr_raster_band_binned(fr, rm, n_meshes, &bins, n_bands, &b.gb, NULL), GR_EINVAL);
    assert_int_equal(gr_raster_band_binned(fr, rm, n_meshes, &bins, -1, &b.gb, NULL), GR_EINVAL);
    if (n_meshes > 1) {
        assert_int_equal(gr_raster_band_binned(fr, rm, n_meshes - 1, &bins, 0, &b.gb, NULL), GR_EINVAL);
    }
    gb_free(&a);
    gb_free(&b);
    free(mem);
}

static void test_binned_grid_and_cave(void **state)
{
    scene s;
    static const int rows[] = {1, 7, 16, 64};
    size_t r;
    (void)state;
    scene_build(&s, 320, 240, 256);
    for (r = 0; r < sizeof rows / sizeof rows[0]; r++) {
        expect_binned_same(&s.fr, s.rm, 2, rows[r]);
    }
    scene_free(&s);
}

static void test_binned_random(void **state)
{
    gr_camera cam;
    gr_raster_frame fr;
    tmesh t[2];
    gr_raster_mesh rm[2];
    static const int rows[] = {1, 7, 16, 64};
    const uint32_t nt = 400;
    uint32_t k;
    int m;
    size_t r;
    (void)state;
    make_camera(&cam, &fr, gr_v3(1.0f, 2.0f, 3.0f), gr_v3(0.0f, 0.5f, -5.0f), 60.0f, 160, 120);
    gr_test_seed(4242);
    for (m = 0; m < 2; m++) {
        tm_alloc(&t[m], 3 * nt, nt);
        for (k = 0; k < nt; k++) {
            /* Centres ahead, beside and behind the camera (near-plane
             * crossers), off screen in every direction, sizes from a pixel
             * to far beyond the guard band. One random number a statement,
             * for the same geometry with every compiler. */
            float df = -6.0f + 30.0f * gr_test_rnd();
            float dr = 40.0f * gr_test_rnds();
            float du = 30.0f * gr_test_rnds();
            float sz = (k % 7 == 0) ? 4000.0f : (k % 3 == 0) ? 8.0f : 0.6f;
            gr_vec3 c = gr_v3_madd(gr_v3_madd(gr_v3_madd(cam.pos, cam.fwd, df), cam.right, dr), cam.up, du);
            int e;
            for (e = 0; e < 3; e++) {
                float ox = sz * gr_test_rnds();
                float oy = sz * gr_test_rnds();
                float oz = sz * gr_test_rnds();
                t[m].v[3 * k + e] = gr_v3_add(c, gr_v3(ox, oy, oz));
                t[m].idx[3 * k + e] = 3 * k + e;
                t[m].n[3 * k + e] = gr_v3(0.0f, 1.0f, 0.0f);
            }
        }
        /* A bad index and a non-finite vertex: skipped the same way. */
        t[m].idx[3] = 3 * nt + 5;
        t[m].v[7].x = INFINITY;
        rm[m] = tm_submit(&t[m], &fr, (uint8_t)(m + 1), (uint32_t)m * nt, m);
    }
    for (r = 0; r < sizeof rows / sizeof rows[0]; r++) {
        expect_binned_same(&fr, rm, 2, rows[r]);
    }
    tm_free(&t[0]);
    tm_free(&t[1]);
}

static void test_binned_errors(void **state)
{
    gr_camera cam;
    gr_raster_frame fr;
    gr_raster_bins bins;
    uint32_t mem[64];
    gbuf g;
    (void)state;
    default_camera(&cam, &fr, 32, 24);
    assert_int_equal(gr_raster_bin_size(0, 16, 1, 10), 0);
    assert_int_equal(gr_raster_bin_size(24, 0, 1, 10), 0);
    assert_int_equal(gr_raster_bin_size(24, 16, -1, 10), 0);
    assert_int_equal(gr_raster_bin_size(24, 16, 1, (uint64_t)1 << 31), 0);
    assert_int_equal(gr_raster_bin_size(24, 16, 0, 0), 4);
    assert_int_equal(gr_raster_bin(NULL, NULL, 0, 16, mem, sizeof mem, &bins, NULL), GR_EINVAL);
    assert_int_equal(gr_raster_bin(&fr, NULL, 0, 16, NULL, sizeof mem, &bins, NULL), GR_EINVAL);
    assert_int_equal(gr_raster_bin(&fr, NULL, 0, 16, (char *)mem + 1, 16, &bins, NULL), GR_EINVAL);
    assert_int_equal(gr_raster_bin(&fr, NULL, 0, 0, mem, sizeof mem, &bins, NULL), GR_EINVAL);
    assert_int_equal(gr_raster_bin(&fr, NULL, 0, 16, mem, sizeof mem, NULL, NULL), GR_EINVAL);
    /* No meshes: two empty bands, drawn as nothing. */
    assert_int_equal(gr_raster_bin(&fr, NULL, 0, 16, mem, sizeof mem, &bins, NULL), GR_OK);
    assert_int_equal(bins.n_bands, 2);
    gb_alloc(&g, 32, 16);
    assert_int_equal(gr_raster_band_binned(&fr, NULL, 0, &bins, 1, &g.gb, NULL), GR_OK);
    assert_int_equal(g.gb.y0, 16);
    assert_int_equal(g.gb.y1, 24);
    assert_int_equal(g.gb.id[0], GR_GB_NO_ID);
    assert_int_equal(gr_raster_band_binned(&fr, NULL, 0, NULL, 0, &g.gb, NULL), GR_EINVAL);
    assert_int_equal(gr_raster_band_binned(&fr, NULL, 0, &bins, 0, NULL, NULL), GR_EINVAL);
    bins.height = 23;
    assert_int_equal(gr_raster_band_binned(&fr, NULL, 0, &bins, 0, &g.gb, NULL), GR_EINVAL);
    gb_free(&g);
}

/* ---- degenerate input -------------------------------------------------------- */

static void test_degenerate_and_nan(void **state)
{
    gr_camera cam;
    gr_raster_frame fr;
    tmesh t, ref;
    gr_raster_mesh rm, rr;
    gbuf g, gr;
    const int W = 48, H = 40;
    uint32_t k;
    float nan = (float)NAN, inf = (float)INFINITY;
    (void)state;
    make_camera(&cam, &fr, gr_v3(0.0f, 0.0f, 0.0f), gr_v3(0.0f, 0.0f, -1.0f), 60.0f, W, H);
    tm_alloc(&t, 24, 10);
    t.v[0] = gr_v3(-1.0f, -1.0f, -3.0f); /* 0: a good triangle */
    t.v[1] = gr_v3(1.0f, -1.0f, -3.0f);
    t.v[2] = gr_v3(0.0f, 1.0f, -3.0f);
    t.v[3] = gr_v3(0.5f, 0.5f, -2.0f);   /* 1: all three the same point */
    t.v[4] = gr_v3(-1.0f, 0.0f, -2.0f);  /* 2: collinear */
    t.v[5] = gr_v3(0.0f, 0.0f, -2.0f);
    t.v[6] = gr_v3(1.0f, 0.0f, -2.0f);
    t.v[7] = gr_v3(nan, 0.0f, -2.0f);    /* 3: NaN vertex */
    t.v[8] = gr_v3(inf, 0.0f, -2.0f);    /* 4: infinite vertex */
    t.v[9] = gr_v3(0.0f, 3.0e9f, -2.0f); /* 5: beyond GR_RASTER_MAX_COORD */
    t.v[10] = gr_v3(50.0f, 0.0f, -2.0f); /* 6: off screen to the right */
    t.v[11] = gr_v3(51.0f, 1.0f, -2.0f);
    t.v[12] = gr_v3(52.0f, 0.0f, -2.5f);
    t.v[13] = gr_v3(-1.0f, 0.0f, 2.0f);  /* 7: behind the camera */
    t.v[14] = gr_v3(1.0f, 0.0f, 2.0f);
    t.v[15] = gr_v3(0.0f, 1.0f, 2.0f);
    t.v[16] = gr_v3(0.0f, -2.0f, -1.0f); /* 8: edge-on (plane through the camera) */
    t.v[17] = gr_v3(0.0f, 2.0f, -5.0f);
    t.v[18] = gr_v3(0.0f, 0.0f, -9.0f);
    t.v[19] = gr_v3(0.2f, 0.2f, -2.0f);  /* 9: a sliver thinner than 1/256 px */
    t.v[20] = gr_v3(0.6f, 0.2f, -2.0f);
    t.v[21] = gr_v3(0.4f, 0.2000001f, -2.0f);
    {
        uint32_t ix[30] = {0, 1, 2, 3, 3, 3, 4, 5, 6, 7, 1, 2, 0, 8, 2, 9, 1, 0,
                           10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21};
        memcpy(t.idx, ix, sizeof ix);
    }
    rm = tm_submit(&t, &fr, GR_GB_ROCK, 0, 0);
    assert_int_equal(t.xf[7].clip, 0x80u);
    assert_int_equal(t.xf[8].clip, 0x80u);
    assert_int_equal(t.xf[9].clip, 0x80u);
    gb_alloc(&g, W, H);
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, H, &g.gb, NULL), GR_OK);
    /* Only triangle 0 shows, exactly as when alone. */
    tm_alloc(&ref, 3, 1);
    memcpy(ref.v, t.v, 3 * sizeof(gr_vec3));
    ref.idx[0] = 0;
    ref.idx[1] = 1;
    ref.idx[2] = 2;
    rr = tm_submit(&ref, &fr, GR_GB_ROCK, 0, 0);
    gb_alloc(&gr, W, H);
    assert_int_equal(gr_raster_band(&fr, &rr, 1, 0, H, &gr.gb, NULL), GR_OK);
    expect_same(&g, &gr, W * H);
    for (k = 0; k < (uint32_t)(W * H); k++) {
        assert_true(g.gb.what[k] == GR_GB_NONE || g.gb.id[k] == 0);
    }
    /* An index out of range is skipped. */
    t.idx[0] = 1000;
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, H, &g.gb, NULL), GR_OK);
    for (k = 0; k < (uint32_t)(W * H); k++) {
        assert_int_equal(g.gb.what[k], GR_GB_NONE);
    }
    /* An empty mesh and an empty band are fine. */
    t.m.n_tris = 0;
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, H, &g.gb, NULL), GR_OK);
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 5, 5, &g.gb, NULL), GR_OK);
    assert_int_equal(gr_raster_band(&fr, NULL, 0, 0, H, &g.gb, NULL), GR_OK);
    gb_free(&g);
    gb_free(&gr);
    tm_free(&t);
    tm_free(&ref);
}

/* ---- normals and the back flag ------------------------------------------------ */

static void test_normals_and_back_flag(void **state)
{
    gr_camera cam;
    gr_raster_frame fr;
    tmesh t;
    gr_raster_mesh rm;
    gbuf g;
    const int W = 32, H = 32;
    int i, n = 0;
    (void)state;
    make_camera(&cam, &fr, gr_v3(0.0f, 0.0f, 0.0f), gr_v3(0.0f, 0.0f, -1.0f), 60.0f, W, H);
    tm_alloc(&t, 3, 1);
    /* Counter-clockwise seen from the camera: its winding faces +z, the
     * camera. */
    t.v[0] = gr_v3(-2.0f, -2.0f, -3.0f);
    t.v[1] = gr_v3(2.0f, -2.0f, -3.0f);
    t.v[2] = gr_v3(0.0f, 2.0f, -3.0f);
    t.n[0] = gr_test_unit(1.0, 0.0, 1.0);
    t.n[1] = gr_test_unit(-1.0, 0.0, 1.0);
    t.n[2] = gr_test_unit(0.0, 1.0, 1.0);
    t.idx[0] = 0;
    t.idx[1] = 1;
    t.idx[2] = 2;
    gb_alloc(&g, W, H);
    rm = tm_submit(&t, &fr, GR_GB_ROCK, 0, 0);
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, H, &g.gb, NULL), GR_OK);
    for (i = 0; i < W * H; i++) {
        if (g.gb.what[i] != GR_GB_NONE) {
            n++;
            assert_int_equal(g.gb.flags[i], 0);
            gr_test_assert_near((double)g.gb.nrm[i].z, 1.0, 1e-6);
            gr_test_assert_near((double)g.gb.depth[i], 3.0, 1e-6);
        }
    }
    assert_true(n > 100);
    /* Wound the other way: the flat normal points away, the flag says so. */
    t.idx[1] = 2;
    t.idx[2] = 1;
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, H, &g.gb, NULL), GR_OK);
    for (i = 0; i < W * H; i++) {
        if (g.gb.what[i] != GR_GB_NONE) {
            assert_int_equal(g.gb.flags[i], GR_GB_BACK);
            gr_test_assert_near((double)g.gb.nrm[i].z, -1.0, 1e-6);
        }
    }
    /* Vertex normals: interpolated with the barycentrics, unit. */
    t.idx[1] = 1;
    t.idx[2] = 2;
    rm.normals = t.n;
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, H, &g.gb, NULL), GR_OK);
    for (i = 0; i < W * H; i++) {
        if (g.gb.what[i] != GR_GB_NONE) {
            double u = (double)g.gb.u[i], v = (double)g.gb.v[i], w = 1.0 - u - v;
            double x = w * (double)t.n[0].x + u * (double)t.n[1].x + v * (double)t.n[2].x;
            double y = w * (double)t.n[0].y + u * (double)t.n[1].y + v * (double)t.n[2].y;
            double z = w * (double)t.n[0].z + u * (double)t.n[1].z + v * (double)t.n[2].z;
            double l = sqrt(x * x + y * y + z * z);
            gr_test_assert_near((double)g.gb.nrm[i].x, x / l, 1e-5);
            gr_test_assert_near((double)g.gb.nrm[i].y, y / l, 1e-5);
            gr_test_assert_near((double)g.gb.nrm[i].z, z / l, 1e-5);
            /* pos = the barycentric mix of the vertices. */
            gr_test_assert_near((double)g.gb.pos[i].x, w * -2.0 + u * 2.0, 1e-5);
            gr_test_assert_near((double)g.gb.pos[i].z, -3.0, 1e-6);
        }
    }
    gb_free(&g);
    tm_free(&t);
}

/* ---- arguments ------------------------------------------------------------------ */

static void test_errors(void **state)
{
    gr_camera cam;
    gr_raster_frame fr;
    gr_raster_config cfg = gr_raster_config_default();
    tmesh t;
    gr_raster_mesh rm;
    gbuf g;
    gr_error err;
    uint32_t cnt[16];
    (void)state;
    assert_true(cfg.near == 0.01f);
    make_camera(&cam, &fr, gr_v3(0.0f, 0.0f, 0.0f), gr_v3(0.0f, 0.0f, -1.0f), 60.0f, 16, 12);
    cfg.near = 0.0f;
    assert_int_equal(gr_raster_frame_init(&fr, &cam, &cfg, &err), GR_EINVAL);
    cfg.near = (float)NAN;
    assert_int_equal(gr_raster_frame_init(&fr, &cam, &cfg, &err), GR_EINVAL);
    assert_int_equal(gr_raster_frame_init(NULL, &cam, NULL, &err), GR_EINVAL);
    cam.width = GR_RASTER_MAX_SIZE + 1;
    assert_int_equal(gr_raster_frame_init(&fr, &cam, NULL, &err), GR_ERANGE);
    cam.width = 16;
    assert_int_equal(gr_raster_frame_init(&fr, &cam, NULL, &err), GR_OK);

    assert_true(gr_gbuffer_size(0, 4) == 0);
    assert_true(gr_gbuffer_size(4, 0) == 0);
    assert_true(gr_gbuffer_size(GR_RASTER_MAX_SIZE + 1, 1) == 0);
    assert_true(gr_gbuffer_size(16, 4) == 16u * 4u * 52u + 4u * 20u);
    {
        uint64_t mem[64];
        gr_gbuffer gb;
        assert_int_equal(gr_gbuffer_init(&gb, 16, 4, mem, 16, &err), GR_EINVAL);
        assert_int_equal(gr_gbuffer_init(&gb, 16, 4, (char *)mem + 4, sizeof mem, &err), GR_EINVAL);
        assert_int_equal(gr_gbuffer_init(&gb, 2, 2, mem, sizeof mem, &err), GR_OK);
    }

    tm_alloc(&t, 3, 1);
    t.v[0] = gr_v3(-1.0f, -1.0f, -3.0f);
    t.v[1] = gr_v3(1.0f, -1.0f, -3.0f);
    t.v[2] = gr_v3(0.0f, 1.0f, -3.0f);
    rm = tm_submit(&t, &fr, GR_GB_WATER, 0, 0);
    gb_alloc(&g, 16, 4);
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, 4, &g.gb, &err), GR_OK);
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, 5, &g.gb, &err), GR_EINVAL); /* taller than rows */
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 10, 13, &g.gb, &err), GR_EINVAL); /* past height */
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 3, 2, &g.gb, &err), GR_EINVAL);
    assert_int_equal(gr_raster_band(&fr, &rm, -1, 0, 4, &g.gb, &err), GR_EINVAL);
    assert_int_equal(gr_raster_band(&fr, NULL, 1, 0, 4, &g.gb, &err), GR_EINVAL);
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, 4, NULL, &err), GR_EINVAL);
    assert_int_equal(gr_raster_band(NULL, &rm, 1, 0, 4, &g.gb, &err), GR_EINVAL);
    rm.what = 0;
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, 4, &g.gb, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "what"));
    rm.what = 1;
    rm.id_offset = 0xffffffffu;
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, 4, &g.gb, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "GR_GB_NO_ID"));
    rm.id_offset = 0xfffffffeu; /* the last id is GR_GB_NO_ID - 1 */
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, 4, &g.gb, &err), GR_OK);
    rm.xf = NULL;
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, 4, &g.gb, &err), GR_EINVAL);
    assert_int_equal(gr_raster_overdraw(&fr, &rm, 1, 0, 1, cnt, &err), GR_EINVAL);
    assert_int_equal(gr_raster_overdraw(&fr, NULL, 0, 0, 1, NULL, &err), GR_EINVAL);
    gb_free(&g);
    /* A G-buffer of another width. */
    rm.xf = t.xf;
    gb_alloc(&g, 15, 4);
    assert_int_equal(gr_raster_band(&fr, &rm, 1, 0, 4, &g.gb, &err), GR_EINVAL);
    gb_free(&g);
    /* NULL arguments to the transform do nothing. */
    gr_raster_transform(NULL, t.v, 3, t.xf);
    gr_raster_transform(&fr, NULL, 3, t.xf);
    tm_free(&t);
}

/* ---- the fast paths against the reference arithmetic ----------------------- */

static void test_transform_ranges(void **state)
{
    gr_camera cam;
    gr_raster_frame fr;
    const uint32_t n = 1003; /* not a multiple of 4: a scalar tail */
    gr_vec3 *v = calloc(n, sizeof *v);
    gr_raster_vertex *all = calloc(n + 1, sizeof *all), *one = calloc(n + 1, sizeof *one);
    uint32_t k;
    (void)state;
    assert_non_null(v);
    assert_non_null(all);
    assert_non_null(one);
    make_camera(&cam, &fr, gr_v3(1.0f, 2.0f, 3.0f), gr_v3(0.0f, 0.5f, -5.0f), 60.0f, 160, 120);
    gr_test_seed(777);
    for (k = 0; k < n; k++) {
        /* Ahead, behind, through the near plane, beyond the guard band,
         * huge, and now and then not finite. One random number a
         * statement. */
        float sc = (k % 5 == 0) ? 1.0e6f : (k % 5 == 1) ? 0.02f : 30.0f;
        float x = sc * gr_test_rnds();
        float y = sc * gr_test_rnds();
        float z = sc * gr_test_rnds();
        v[k] = gr_v3_add(cam.pos, gr_v3(x, y, z));
        if (k % 97 == 3) {
            v[k].y = NAN;
        } else if (k % 89 == 5) {
            v[k].z = -INFINITY;
        } else if (k % 83 == 7) {
            v[k].x = 3.0e9f;
        } else if (k % 79 == 11) {
            v[k] = gr_v3_madd(cam.pos, cam.fwd, fr.near); /* on the near plane */
        }
    }
    memset(all, 0xa5, (n + 1) * sizeof *all);
    memset(one, 0x5a, (n + 1) * sizeof *one);
    gr_raster_transform(&fr, v, n, all);
    for (k = 0; k < n; k++) {
        gr_raster_transform(&fr, v + k, 1, one + k);
    }
    assert_memory_equal(all, one, n * sizeof *all);
    /* Nothing past the end is written. */
    assert_int_equal(((unsigned char *)(all + n))[0], 0xa5);
    /* From an odd start (the vector path on other groups of four). */
    gr_raster_transform(&fr, v + 1, n - 1, all + 1);
    assert_memory_equal(all, one, n * sizeof *all);
    free(v);
    free(all);
    free(one);
}

/* Every covered pixel of a band against the closed form of docs/raster.md
 * ("Depth and interpolation"), written out here in the documented order:
 * the G-buffer must hold exactly these bits, whichever path (four pixels
 * at a time or one) computed them. */
static void expect_closed_form(const gr_raster_frame *fr, const gr_raster_mesh *rm, const gbuf *g,
                               int y0, int y1)
{
    const gr_camera *c = &fr->cam;
    int i, j;
    for (j = y0; j < y1; j++) {
        const float sy = (1.0f - (2.0f * ((float)j + 0.5f) / (float)c->height)) * c->tan_half_h;
        for (i = 0; i < c->width; i++) {
            const size_t p = (size_t)(j - y0) * (size_t)c->width + (size_t)i;
            const float sx = ((2.0f * ((float)i + 0.5f) / (float)c->width) - 1.0f) * c->aspect * c->tan_half_h;
            const gr_raster_mesh *m;
            const uint32_t *ix;
            const gr_raster_vertex *a, *b, *d;
            gr_vec3 v0, e1, e2, nn, aa, bb, pos, nrm;
            float c0, nd, inv, u, v, z;
            if (g->gb.what[p] == GR_GB_NONE) {
                continue;
            }
            m = &rm[g->gb.mesh[p]];
            ix = m->mesh->idx + 3u * (size_t)(g->gb.id[p] - m->id_offset);
            a = &m->xf[ix[0]];
            b = &m->xf[ix[1]];
            d = &m->xf[ix[2]];
            v0 = gr_v3(a->x, a->y, a->z);
            e1 = gr_v3(b->x - a->x, b->y - a->y, b->z - a->z);
            e2 = gr_v3(d->x - a->x, d->y - a->y, d->z - a->z);
            nn = gr_v3_cross(e1, e2);
            aa = gr_v3_cross(e2, v0);
            bb = gr_v3_cross(v0, e1);
            c0 = gr_v3_dot(v0, nn);
            nd = ((nn.x * sx) + (nn.y * sy)) + nn.z;
            inv = 1.0f / nd;
            u = (((aa.x * sx) + (aa.y * sy)) + aa.z) * inv;
            v = (((bb.x * sx) + (bb.y * sy)) + bb.z) * inv;
            z = c0 * inv;
            pos = gr_v3_madd(c->pos, gr_v3_madd(gr_v3_madd(c->fwd, c->right, sx), c->up, sy), z);
            assert_memory_equal(&g->gb.depth[p], &z, sizeof z);
            assert_memory_equal(&g->gb.u[p], &u, sizeof u);
            assert_memory_equal(&g->gb.v[p], &v, sizeof v);
            assert_memory_equal(&g->gb.pos[p], &pos, sizeof pos);
            if (m->normals != NULL) {
                const gr_vec3 n0 = m->normals[ix[0]];
                float l2;
                nrm = gr_v3_madd(gr_v3_madd(n0, gr_v3_sub(m->normals[ix[1]], n0), u),
                                 gr_v3_sub(m->normals[ix[2]], n0), v);
                l2 = gr_v3_dot(nrm, nrm);
                assert_true(l2 > 0.0f);
                nrm = gr_v3_scale(nrm, 1.0f / sqrtf(l2));
                assert_memory_equal(&g->gb.nrm[p], &nrm, sizeof nrm);
            }
        }
    }
}

static void test_resolve_closed_form(void **state)
{
    scene s;
    gbuf g;
    const int W = 320, H = 240, rows = 40;
    int y;
    (void)state;
    scene_build(&s, W, H, 256);
    gb_alloc(&g, W, rows);
    for (y = 0; y < H; y += rows) {
        assert_int_equal(gr_raster_band(&s.fr, s.rm, 2, y, y + rows, &g.gb, NULL), GR_OK);
        expect_closed_form(&s.fr, s.rm, &g, y, y + rows);
    }
    gb_free(&g);
    scene_free(&s);
}

static void test_grid_rows(void **state)
{
    gr_scene sc;
    gr_waves_desc d;
    gr_waves *w = NULL;
    void *mem;
    size_t sz;
    const int n = 37;
    const size_t nv = (size_t)n * n, ni = 6u * (size_t)(n - 1) * (size_t)(n - 1);
    gr_vec3 *p0 = calloc(nv, sizeof *p0), *n0 = calloc(nv, sizeof *n0);
    gr_vec3 *p1 = calloc(nv, sizeof *p1), *n1 = calloc(nv, sizeof *n1);
    uint32_t *i0 = calloc(ni, sizeof *i0), *i1 = calloc(ni, sizeof *i1);
    gr_error err;
    int j;
    (void)state;
    assert_true(p0 && n0 && p1 && n1 && i0 && i1);
    /* The default scene's waves as a small spectral patch (choppy, and
     * calmed in the cave's box). */
    gr_scene_default(&sc);
    d = sc.waves;
    d.model = GR_WAVES_SPECTRUM;
    d.resolution = 32;
    sz = gr_waves_size_bytes(&d);
    assert_true(sz > 0);
    mem = malloc(sz + 16);
    assert_non_null(mem);
    assert_int_equal(gr_waves_init(&d, 7u, mem, sz, &w, &err), GR_OK);
    gr_waves_update(w, 1.25);
    assert_int_equal(gr_water_grid_build(w, n, -30.0f, -40.0f, 11.0f, 5.0f, p0, n0, i0, &err), GR_OK);
    /* Row ranges in any order, the indices apart. */
    for (j = n; j > 0; j -= 5) {
        int lo = (j - 5 < 0) ? 0 : j - 5;
        assert_int_equal(gr_water_grid_vertices(w, n, -30.0f, -40.0f, 11.0f, 5.0f, lo, j, p1, n1, &err),
                         GR_OK);
    }
    assert_int_equal(gr_water_grid_indices(n, i1, &err), GR_OK);
    assert_memory_equal(p0, p1, nv * sizeof *p0);
    assert_memory_equal(n0, n1, nv * sizeof *n0);
    assert_memory_equal(i0, i1, ni * sizeof *i0);
    /* An empty range is fine; others are checked. */
    assert_int_equal(gr_water_grid_vertices(w, n, -8.0f, -9.0f, 11.0f, 5.0f, 3, 3, p1, n1, &err), GR_OK);
    assert_int_equal(gr_water_grid_vertices(w, n, -8.0f, -9.0f, 11.0f, 5.0f, -1, 3, p1, n1, &err),
                     GR_EINVAL);
    assert_int_equal(gr_water_grid_vertices(w, n, -8.0f, -9.0f, 11.0f, 5.0f, 4, 3, p1, n1, &err),
                     GR_EINVAL);
    assert_int_equal(gr_water_grid_vertices(w, n, -8.0f, -9.0f, 11.0f, 5.0f, 0, n + 1, p1, n1, &err),
                     GR_EINVAL);
    assert_int_equal(gr_water_grid_vertices(w, n, 1.0f, -9.0f, 1.0f, 5.0f, 0, n, p1, n1, &err),
                     GR_EINVAL);
    assert_int_equal(gr_water_grid_vertices(NULL, n, -8.0f, -9.0f, 11.0f, 5.0f, 0, n, p1, n1, &err),
                     GR_EINVAL);
    assert_int_equal(gr_water_grid_vertices(w, n, -8.0f, -9.0f, 11.0f, 5.0f, 0, n, NULL, n1, &err),
                     GR_EINVAL);
    assert_int_equal(gr_water_grid_indices(1, i1, &err), GR_EINVAL);
    assert_int_equal(gr_water_grid_indices(n, NULL, &err), GR_EINVAL);
    free(mem);
    free(p0);
    free(n0);
    free(p1);
    free(n1);
    free(i0);
    free(i1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fill_rule_random_tessellation),
        cmocka_unit_test(test_fill_rule_vertices_on_centres),
        cmocka_unit_test(test_no_cracks_fine_grid),
        cmocka_unit_test(test_agrees_with_raycast),
        cmocka_unit_test(test_agrees_with_raycast_water),
        cmocka_unit_test(test_near_plane_clipping),
        cmocka_unit_test(test_guard_band_clipping),
        cmocka_unit_test(test_zbuffer_order),
        cmocka_unit_test(test_bands_and_determinism),
        cmocka_unit_test(test_binned_grid_and_cave),
        cmocka_unit_test(test_binned_random),
        cmocka_unit_test(test_binned_errors),
        cmocka_unit_test(test_degenerate_and_nan),
        cmocka_unit_test(test_normals_and_back_flag),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_transform_ranges),
        cmocka_unit_test(test_resolve_closed_form),
        cmocka_unit_test(test_grid_rows),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
