/*
 * bench_int.h - helpers shared by the CLI's benchmarks (bench.c: `grotto
 * bench bvh`; bench_raster.c: raster; bench_transport.c: transport and
 * paper; bench_pareto.c: pareto; bench_svg.c: their charts). Not part of
 * the library.
 */
#ifndef GROTTO_CLI_BENCH_INT_H
#define GROTTO_CLI_BENCH_INT_H

#include "cli.h"

/* The median of v[0 .. n) (n >= 1); sorts v in place. */
double bench_median(double *v, int n);

/* (Integer options go through cli_parse_int in cli.h.) */

/* Prints "key": v (6 significant digits) and, unless last, ", ". */
void bench_json_num(const char *key, double v, int last);

/* `grotto bench raster` (bench_raster.c): argv[1] is "raster". */
int cli_bench_raster(int argc, char **argv);
void cli_help_bench_raster(void);

/* `grotto bench transport` (bench_transport.c): argv[1] is "transport". */
int cli_bench_transport(int argc, char **argv);
void cli_help_bench_transport(void);
int cli_bench_paper(int argc, char **argv);
void cli_help_bench_paper(void);

/* `grotto bench glow` (bench_glow.c): argv[1] is "glow". */
int cli_bench_glow(int argc, char **argv);
void cli_help_bench_glow(void);

/* The transport benchmarks' pieces (bench_transport.c), shared with
 * `grotto bench pareto` (bench_pareto.c). The parts of a pixel, by
 * index: reflection, transmission (the sum of the next six), floor-sun,
 * floor-sky, scatter-sun, scatter-sky, rock-below, multiple. */
#define BT_N_PARTS 8
extern const char *const bt_part_names[BT_N_PARTS];
gr_vec3 bt_part(const gr_shader_pixel *p, int k);

/* A scene's shading context with its transport. */
typedef struct bt_ctx {
    gr_scene s;
    cli_world w;
    gr_renderer r;  /* ray cast, at the size bt_setup was given */
    void *mem;      /* r's block */
    int threads;
} bt_ctx;

/* Sets up c->s at w x h over the world c->w (the caller loaded it), the
 * fields precomputed (the seconds in *pre_s, may be NULL); bt_free
 * releases what it made (not the world). */
gr_status bt_setup(bt_ctx *c, int w, int h, int threads, double *pre_s, gr_error *err);
void bt_free(bt_ctx *c);
/* Every pixel's parts into px[w * h], at the pixel centres. */
void bt_parts(const bt_ctx *c, int w, int h, int threads, gr_shader_pixel *px);
/* The parts of scene s at w x h into a fresh array (free()); the seconds
 * of the pixels (not the setup) in *secs (may be NULL). */
gr_shader_pixel *bt_render(const gr_scene *s, cli_world *world, int w, int h, int threads,
                       double *secs, gr_error *err);
/* sqrt(sum |a - b|^2 / sum |b|^2) of part k over b's water pixels. */
double bt_rel_rmse(const gr_shader_pixel *a, const gr_shader_pixel *b, size_t n, int k);
/* The mean of part k (channels averaged) over the water pixels of mask
 * (NULL: all of them). */
double bt_region_mean(const gr_shader_pixel *a, const unsigned char *mask, size_t n, int k);
/* The scene of o and its world, for the fast path; *all: the threads the
 * benchmarks run on. */
gr_status bt_load(const cli_scene_opts *o, gr_scene *s, cli_world *world, int *all,
                  gr_error *err);

/* Text appended into a buffer of fixed capacity: bench_put is printf
 * into p + len; one that does not fit sets overflow and writes nothing
 * more (bench_svg.c). */
typedef struct bench_buf {
    char *p;
    size_t len, cap;
    int overflow;
} bench_buf;
void bench_put(bench_buf *b, const char *fmt, ...);

/* A series of a chart: n points (x[i], y[i]), each with a label for its
 * tooltip (labels may be NULL). */
typedef struct bench_series {
    const char *name;
    int n;
    const double *x, *y;
    const char *const *labels;
} bench_series;

/* Writes a log-log chart of the series to path (SVG, atomically): whole
 * decades on both axes, points that are not positive left out, the
 * points flagged in front (over the series in order, one flag a point;
 * may be NULL) joined by a dashed staircase and ringed, and a dotted
 * level at floor_y named floor_name (none if floor_y <= 0 or the name is
 * NULL; e.g. the ruler's own noise) (bench_svg.c). */
gr_status bench_svg_chart(const char *path, const char *title, const char *xlabel,
                          const char *ylabel, const bench_series *s, int ns,
                          const unsigned char *front, double floor_y, const char *floor_name,
                          gr_error *err);

/* front[i] = 1 if no other point is at least as good in both x and y and
 * better in one (lower is better; points that are not positive are never
 * on it). */
void bench_pareto_front(const double *x, const double *y, int n, unsigned char *front);

/* `grotto bench pareto` (bench_pareto.c). */
int cli_bench_pareto(int argc, char **argv);
void cli_help_bench_pareto(void);

#endif /* GROTTO_CLI_BENCH_INT_H */
