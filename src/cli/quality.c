/*
 * quality.c - `grotto render --quality auto --max-error E`: the cheapest
 * precompute settings whose error on this scene stays under E, found by a
 * pilot on the scene itself (docs/limits.md, "Modelling no more than the
 * scene needs").
 *
 * The settings are a ladder of five levels, cheapest first (floor grid
 * N, volume grid K, rays M, SH bands, steps), every knob but the bands
 * about 1.5 times the level before's; the grids' nodes are spread by the extent's aspect, so
 * that cells are square (the waterline's line came from cells 1.7 times
 * longer than wide). With no cave the fields are the same everywhere:
 * the grids are 2 x 2 (the precompute is a few dozen points) and only M,
 * the bands and the steps climb.
 * The pilot renders the transmitted light at PILOT_W pixels across (64
 * read the built-in grotto's first two levels 0.2 % apart where 160 read
 * 1.1 %: the errors sit in features a coarse pilot misses),
 * single scattering (the parts these knobs drive; the multiple-
 * scattering grid keeps its settings), by the fast path at each level in
 * turn from the cheapest, and stops at the first level whose expected
 * error is at most E: three times its relative RMSE over the water
 * pixels against the next level (the error of a first-order knob grown
 * 1.5 times falls to 2/3, so the distance is a third of the error). The pilot's pixels sample
 * the same fields as the frame's, so its RMSE estimates the frame's. No
 * reference is rendered (at a size and spp a pilot can afford, its noise
 * was larger than the targets: 9 % on the built-in grotto at 48 x 36 and
 * 64 spp), so what every level shares is not seen: the band limit at a
 * sharp opening, the walls' bias (docs/limits.md). If no level meets E,
 * the finest is used and the expected error says so.
 * Nothing is fitted to a scene: the ladder and the pilot's size are
 * fixed (chosen on the built-in grotto and underwater-opening; docs
 * report auto on two scenes kept out of that, t-entrance and
 * clear-water).
 */
#include "bench_int.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PILOT_W 160 /* pixels across (at most the image's); the height by its aspect */

typedef struct q_level {
    int n, levels, rays, bands, steps;
} q_level;

/* Every knob grows from one level to the next (the grids, M and the
 * steps by about 1.5; the bands 3, 4, then 5 at the top), so that the
 * pilot sees each knob's share: a knob equal in two levels hides its
 * error from their difference (with 3 bands in the first two levels, the
 * built-in grotto's first level read 0.2 % from the second and 2.1 %
 * from the reference). The last is the paper's but for 5 bands: a level
 * finer still, only there to judge it, cost the pilot a minute. */
static const q_level ladder[] = {
    {8, 2, 192, 3, 8},    {12, 3, 384, 4, 12}, {16, 4, 768, 4, 16},
    {24, 6, 1536, 4, 24}, {32, 8, 3072, 5, 32},
};
#define N_LEVELS ((int)(sizeof ladder / sizeof ladder[0]))

static int iround(double v) { return (int)(v + 0.5); }

static int clampi(int v, int lo, int hi) { return (v < lo) ? lo : ((v > hi) ? hi : v); }

/* Level l's settings into s, the grids spread by the extent's aspect. */
static void apply(gr_scene *s, const gr_mesh *mesh, int l)
{
    const q_level *q = &ladder[l];
    gr_real ext[4];
    double ax = 1.0, az = 1.0;
    int nx = 2, nz = 2;
    gr_transport_extent(s, mesh, ext);
    if (!s->cave.none) {
        double ex = (double)(ext[2] - ext[0]), ez = (double)(ext[3] - ext[1]);
        ax = gr_sqrt(ex / ez);
        az = gr_sqrt(ez / ex);
        nx = clampi(iround((double)q->n * ax), 2, 1024);
        nz = clampi(iround((double)q->n * az), 2, 1024);
    }
    s->render.floor_grid[0] = nx;
    s->render.floor_grid[1] = nz;
    s->render.volume_grid[0] = nx;
    s->render.volume_grid[1] = nz;
    s->render.volume_grid[2] = q->levels;
    s->render.rays = q->rays;
    s->render.sh_bands = q->bands;
    s->render.steps = q->steps;
}


gr_status cli_quality_auto(gr_scene *s, cli_world *w, double max_err, int threads,
                           cli_quality *q, gr_error *err)
{
    gr_scene ps = *s;
    const gr_mesh *mesh = (!s->cave.builtin && !s->cave.none) ? &w->mesh : NULL;
    int pw = (s->image.width < PILOT_W) ? s->image.width : PILOT_W, ph = 0, l = 0;
    size_t n = 0;
    gr_shader_pixel *prev = NULL;
    double t0 = cli_now();
    memset(q, 0, sizeof *q);
    q->max_error = max_err;
    q->level = N_LEVELS - 1;
    q->n_levels = N_LEVELS;
    ph = clampi(iround((double)pw * (double)s->image.height / (double)s->image.width), 1, 1024);
    n = (size_t)pw * (size_t)ph;
    ps.render.multiple = 0;
    ps.render.transmission_tol = 0.0f;
    ps.render.samples = 1;
    ps.render.method = GR_METHOD_FAST;
    for (l = 0; l < N_LEVELS; l++) {
        gr_shader_pixel *f = NULL;
        apply(&ps, mesh, l);
        f = bt_render(&ps, w, pw, ph, threads, NULL, err);
        if (f == NULL) {
            free(prev);
            return err->code;
        }
        if (prev != NULL) {
            /* level l - 1's error from its distance d to level l: with
             * errors first order in the knobs, which grow 1.5x a level,
             * e_l = 1.5 e_(l+1), so e_(l-1) = d / (1 - 1 / 1.5) = 3 d */
            double d = bt_rel_rmse(prev, f, n, 1);
            q->expected = 3.0 * d;
            q->level = l - 1;
            if (q->expected <= max_err) {
                q->met = 1;
                free(f);
                break;
            }
            /* the last level has no finer one: its own error, 2/3 of
             * the one before's, is 2 d */
            q->level = l;
            q->expected = 2.0 * d;
            q->met = (l == N_LEVELS - 1 && q->expected <= max_err);
        }
        free(prev);
        prev = f;
    }
    free(prev);
    q->pilot_w = pw;
    q->pilot_h = ph;
    apply(s, mesh, q->level);
    q->pilot_s = cli_now() - t0;
    return GR_OK;
}
