/*
 * frame.c - one frame of `grotto render`: the waves at time t, then
 * primary visibility and shading, row band by row band.
 *
 * Two ways to find what each pixel sees (--primary):
 *   raster   (the default) the scanline rasterizer draws the displaced
 *            surface grid (waves.grid^2 vertices over the water the camera
 *            sees) and the cave into a G-buffer band of BAND_ROWS rows
 *            (from the frame's bins, gr_raster_bin, so a band walks only
 *            the triangles that reach it), which is then shaded; pixels
 *            that see neither (the sea beyond the grid, the sky) fall back
 *            to the camera ray.
 *   raycast  a camera ray per pixel against the cave's BVH and the mean
 *            surface y = 0; the water's normal there comes from the wave
 *            model (the paper's split: waves shape the reflection, the
 *            mean surface the geometry). The library's gr_fl_render_rows,
 *            as the golden test renders. On a flat sea both agree to
 *            rounding (the rasterizer interpolates the point the camera
 *            ray meets: linear radiance within about 900 ulps, 8-bit
 *            output the same bytes at tests/cli/run.sh's sizes, which it
 *            checks).
 * Bands are independent and each thread has its own G-buffer, so the image
 * has the same bits for any thread count.
 * Pixels are areas (render.samples = S): the rasterizer draws the sample
 * grid, S times as wide and as tall as the image (the camera fl->sub), in
 * bands of band_rows(S) sample rows, a whole number of pixel rows; each
 * band is shaded into its pixels, every one the mean of its S x S samples
 * (gr_fl_shade_gbuffer). So a G-buffer holds at most BAND_ROWS sample rows
 * (about S times the memory of S = 1, whatever the image's height), and
 * the bytes are those of the larger image averaged, since bands of any
 * height give the same G-buffer. The ray caster samples in
 * gr_fl_render_rows.
 */
#include "cli.h"
#include "grotto/raster.h"
#include "grotto/shade.h"
#include "grotto/water.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if GR_OPENMP
#include <omp.h>
#endif

#define BAND_ROWS 16
#define GRID_REACH GR_R(400.0) /* m: how far the surface grid reaches */
#define GRID_PAD GR_R(4.0)     /* m: margin for wave displacement */

/* Sample rows of a raster band at S samples a side: as many whole pixel
 * rows as BAND_ROWS sample rows hold (16 for S = 1, 2, 4, 8, 16; 15 for 3
 * and 5), and one pixel row (S sample rows) for S > BAND_ROWS / 2. */
static int band_rows(int s)
{
    return s * ((BAND_ROWS / s > 1) ? (BAND_ROWS / s) : 1);
}

gr_status cli_frame_init(cli_frame *f, const gr_scene *s, cli_world *w, gr_first_light *fl,
                         int raster, int n_threads, gr_error *err)
{
    size_t wb = gr_waves_size_bytes(&s->waves);
    gr_status st = GR_OK;
    int i = 0;

    memset(f, 0, sizeof *f);
    f->scene = s;
    f->w = w;
    f->fl = fl;
    f->raster = raster;
    f->n_threads = (n_threads > 0) ? n_threads : 1;
    f->raster_s = (double *)cli_calloc((size_t)f->n_threads, sizeof(double));
    f->shade_s = (double *)cli_calloc((size_t)f->n_threads, sizeof(double));
    if (f->raster_s == NULL || f->shade_s == NULL) {
        return gr_error_set(err, GR_ENOMEM, "out of memory for the frame's timers");
    }
    f->waves_mem = cli_alloc16(wb);
    if (wb == 0 || f->waves_mem == NULL) {
        return gr_error_set(err, (wb == 0) ? GR_EINVAL : GR_ENOMEM,
                            (wb == 0) ? "cannot set up the waves of the scene"
                                      : "out of memory for the waves (%zu bytes)",
                            wb);
    }
    st = gr_waves_init(&s->waves, s->render.seed, f->waves_mem, wb, &f->waves, err);
    if (st != GR_OK || !raster) {
        return st;
    }
    f->band_rows = band_rows(s->render.samples);
    f->sub_w = s->render.samples * s->image.width;
    f->sub_h = s->render.samples * s->image.height;
    if (f->sub_w > GR_RASTER_MAX_SIZE || f->sub_h > GR_RASTER_MAX_SIZE) {
        return gr_error_set(err, GR_ERANGE,
                            "render.samples = %d: the rasterizer's sample grid, %d x %d, is over "
                            "%d a side; use fewer samples or --primary raycast",
                            s->render.samples, f->sub_w, f->sub_h, GR_RASTER_MAX_SIZE);
    }
    {
        size_t nv = 0, nt = 0;
        f->grid_n = s->waves.grid;
        gr_water_grid_counts(f->grid_n, &nv, &nt);
        f->gpos = (gr_vec3 *)cli_malloc(sizeof(gr_vec3) * nv);
        f->gnrm = (gr_vec3 *)cli_malloc(sizeof(gr_vec3) * nv);
        f->gidx = (uint32_t *)cli_malloc(sizeof(uint32_t) * 3u * nt);
        f->xf_grid = (gr_raster_vertex *)cli_malloc(sizeof(gr_raster_vertex) * nv);
        f->xf_cave = (gr_raster_vertex *)cli_malloc(sizeof(gr_raster_vertex) *
                                                ((size_t)w->mesh.n_verts + 1u));
        f->grid.verts = f->gpos;
        f->grid.idx = f->gidx;
        f->grid.n_verts = (uint32_t)nv;
        f->grid.n_tris = (uint32_t)nt;
        /* The bins of every frame: the bound depends on the triangle
         * counts only (two entries a triangle at most), which do not
         * change between frames. */
        f->bin_size = gr_raster_bin_size(f->sub_h, f->band_rows, 2,
                                         (uint64_t)w->mesh.n_tris + (uint64_t)nt);
        f->bin_mem = (f->bin_size > 0) ? cli_alloc16(f->bin_size) : NULL;
    }
    f->gbs = (gr_gbuffer *)cli_calloc((size_t)f->n_threads, sizeof(gr_gbuffer));
    f->gb_mem = (void **)cli_calloc((size_t)f->n_threads, sizeof(void *));
    if (f->gpos == NULL || f->gnrm == NULL || f->gidx == NULL || f->xf_grid == NULL ||
        f->xf_cave == NULL || f->gbs == NULL || f->gb_mem == NULL || f->bin_mem == NULL) {
        return gr_error_set(err, GR_ENOMEM, "out of memory for the surface grid");
    }
    /* The grid's triangles depend on its size only: once; each frame
     * moves the vertices (grid_rows). */
    st = gr_water_grid_indices(f->grid_n, f->gidx, err);
    if (st != GR_OK) {
        return st;
    }
    for (i = 0; i < f->n_threads && st == GR_OK; i++) {
        size_t gbs = gr_gbuffer_size(f->sub_w, f->band_rows);
        f->gb_mem[i] = cli_alloc16(gbs);
        if (f->gb_mem[i] == NULL) {
            return gr_error_set(err, GR_ENOMEM, "out of memory for the G-buffer");
        }
        st = gr_gbuffer_init(&f->gbs[i], f->sub_w, f->band_rows, f->gb_mem[i], gbs, err);
    }
    return st;
}

void cli_frame_free(cli_frame *f)
{
    int i = 0;
    free(f->waves_mem);
    free(f->gpos);
    free(f->gnrm);
    free(f->gidx);
    free(f->xf_grid);
    free(f->xf_cave);
    for (i = 0; f->gb_mem != NULL && i < f->n_threads; i++) {
        free(f->gb_mem[i]);
    }
    free(f->gb_mem);
    free(f->gbs);
    free(f->bin_mem);
    free(f->raster_s);
    free(f->shade_s);
    memset(f, 0, sizeof *f);
}

/* The surface grid's vertices for this frame, GRID_CHUNKS row ranges on
 * the threads (every vertex is a pure function of its rest position and
 * the waves, so the bits do not depend on the split). */
#define GRID_CHUNKS 16
static gr_status grid_rows(cli_frame *f, gr_real x0, gr_real z0, gr_real x1, gr_real z1,
                           gr_error *err)
{
    gr_status st = GR_OK;
    int c = 0;
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(f->n_threads) if (f->n_threads > 1)
#endif
    for (c = 0; c < GRID_CHUNKS; c++) {
        int j0 = (int)(((long)f->grid_n * c) / GRID_CHUNKS);
        int j1 = (int)(((long)f->grid_n * (c + 1)) / GRID_CHUNKS);
        gr_error e;
        gr_status s = gr_water_grid_vertices(f->waves, f->grid_n, x0, z0, x1, z1, j0, j1, f->gpos,
                                             f->gnrm, &e);
        if (s != GR_OK) {
#if GR_OPENMP
#pragma omp critical(grotto_grid_error)
#endif
            if (st == GR_OK) {
                st = s;
                if (err != NULL) {
                    *err = e;
                }
            }
        }
    }
    return st;
}

gr_status cli_frame_render(cli_frame *f, double t, gr_image *img, cli_progress *prog,
                           gr_error *err)
{
    gr_raster_frame fr;
    gr_raster_mesh meshes[2];
    gr_raster_bins bins;
    /* Raster bands: band_rows sample rows; ray-cast bands: BAND_ROWS pixel
     * rows. */
    int n_meshes = 0, b = 0, done = 0;
    int n_bands = f->raster ? ((f->sub_h + f->band_rows - 1) / f->band_rows)
                            : ((img->height + BAND_ROWS - 1) / BAND_ROWS);
    gr_status st = GR_OK, band_st = GR_OK;

    memset(&bins, 0, sizeof bins);
    gr_waves_update(f->waves, t);
    for (b = 0; b < f->n_threads && f->raster_s != NULL; b++) {
        f->raster_s[b] = f->shade_s[b] = 0.0;
    }
    gr_fl_set_waves(f->fl, f->waves);
    if (f->raster) {
        gr_real x0 = 0, z0 = 0, x1 = 0, z1 = 0;
        gr_water_grid_extent(&f->fl->sub, GRID_REACH, &x0, &z0, &x1, &z1);
        st = grid_rows(f, x0 - GRID_PAD, z0 - GRID_PAD, x1 + GRID_PAD, z1 + GRID_PAD, err);
        if (st == GR_OK) {
            st = gr_raster_frame_init(&fr, &f->fl->sub, NULL, err);
        }
        if (st != GR_OK) {
            return st;
        }
        if (f->w->mesh.n_tris > 0) {
            gr_raster_transform(&fr, f->w->mesh.verts, f->w->mesh.n_verts, f->xf_cave);
            meshes[n_meshes].mesh = &f->w->mesh;
            meshes[n_meshes].normals = f->fl->normals;
            meshes[n_meshes].xf = f->xf_cave;
            meshes[n_meshes].id_offset = 0;
            meshes[n_meshes].what = GR_GB_ROCK;
            n_meshes++;
        }
        gr_raster_transform(&fr, f->grid.verts, f->grid.n_verts, f->xf_grid);
        meshes[n_meshes].mesh = &f->grid;
        meshes[n_meshes].normals = f->gnrm;
        meshes[n_meshes].xf = f->xf_grid;
        meshes[n_meshes].id_offset = f->w->mesh.n_tris;
        meshes[n_meshes].what = GR_GB_WATER;
        n_meshes++;
        /* Once per frame, so each band walks only the triangles that reach
         * it instead of all of them (the same bytes as gr_raster_band). */
        st = gr_raster_bin(&fr, meshes, n_meshes, f->band_rows, f->bin_mem, f->bin_size, &bins,
                           err);
        if (st != GR_OK) {
            return st;
        }
    }
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(f->n_threads)
#endif
    for (b = 0; b < n_bands; b++) {
        int y0 = b * BAND_ROWS;
        int y1 = (y0 + BAND_ROWS < img->height) ? (y0 + BAND_ROWS) : img->height;
        int me = 0, now = 0;
#if GR_OPENMP
        me = omp_get_thread_num();
#endif
        if (f->raster) {
            gr_error e;
            double ta = cli_now(), tb = 0;
            gr_status s = gr_raster_band_binned(&fr, meshes, n_meshes, &bins, b, &f->gbs[me], &e);
            tb = cli_now();
            f->raster_s[me] += tb - ta;
            if (s == GR_OK) {
                gr_fl_shade_gbuffer(f->fl, &f->gbs[me], img);
                f->shade_s[me] += cli_now() - tb;
            } else {
#if GR_OPENMP
#pragma omp critical(grotto_band_error)
#endif
                if (band_st == GR_OK) {
                    band_st = s;
                    if (err != NULL) {
                        *err = e;
                    }
                }
            }
        } else {
            double ta = cli_now();
            gr_fl_render_rows(f->fl, y0, y1, img);
            f->shade_s[me] += cli_now() - ta;
        }
#if GR_OPENMP
#pragma omp atomic capture
#endif
        now = ++done;
#if GR_OPENMP
#pragma omp critical(grotto_progress)
#endif
        cli_progress_update(prog, (double)now / (double)n_bands);
    }
    return band_st;
}
