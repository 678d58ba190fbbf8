/*
 * render.c - `grotto render`, `grotto scene` and `grotto mesh`.
 *
 * render: load the scene and what it points at, precompute the per-vertex
 * sky light, render every row (OpenMP over rows when built with OPENMP=1;
 * rows are independent, so the image has the same bits for any thread
 * count), then write the image atomically: an interrupted or failed render
 * leaves no partial file.
 */
#define _POSIX_C_SOURCE 200809L
#include "bench_int.h"
#include "cli.h"
#include "grotto/fixed.h"
#include "grotto/shade.h"

#include <errno.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <sys/stat.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if GR_OPENMP
#include <omp.h>
#endif

void cli_help_render(void)
{
    printf("usage: grotto render [SCENE] [-o FILE] [--size WxH] [--threads N] [--seed N]\n"
           "                     [--set section.key=value]... [--primary raycast|raster]\n"
           "                     [--time T | --frames A:B [--fps F]] [--quiet]\n"
           "                     [--method fast|reference|first_light] [--spp N]\n"
           "                     [--aov NAME] [--cache FILE] [--samples S] [--stats]\n"
           "                     [--arithmetic float|fixed] [--quality auto [--max-error E]]\n"
           "\n"
           "Renders SCENE (a scene file, docs/scene.md; default: the built-in Blue Grotto).\n"
           "\n"
           "  -o FILE         output image; the extension picks the format: .png (8-bit,\n"
           "                  tone mapped), .ppm (8-bit P6, tone mapped) or .pfm (linear\n"
           "                  float radiance); default grotto.png; - writes PPM to\n"
           "                  stdout, band by band as rendered. 8-bit output is\n"
           "                  exposed by image.exposure: auto (default; from the first\n"
           "                  image's own radiance, in a first pass over that frame) or\n"
           "                  stops, e.g. --set image.exposure=2\n"
           "  --size WxH      image size in pixels (image.width, image.height)\n"
           "  --threads N     threads, 0 = all cores (render.threads)\n"
           "  --seed N        seed of the deterministic sampling (render.seed)\n"
           "  --set K=V       override any scene key, e.g. --set water.depth=5; repeatable,\n"
           "                  applied in order after the scene file\n"
           "  --primary P     how pixels find what they see: raster (default: the scanline\n"
           "                  rasterizer draws the displaced surface grid and the cave\n"
           "                  into G-buffer bands) or raycast (camera rays against the\n"
           "                  cave and the mean surface, with wavy normals; a cross-check)\n"
           "  --time T        the waves at time T seconds (default 0)\n"
           "  --frames A:B    render frames A..B at times frame / fps, into numbered files:\n"
           "                  -o sea.png writes sea-0000.png ..., -o 'f%%03d.png' f000.png ...\n"
           "  --fps F         frames per second for --frames (default 25)\n"
           "  --quiet         no progress line (it is shown only when stderr is a terminal)\n"
           "  --stats         after the images are written, print key=value lines on\n"
           "                  stdout: the times of each stage (medians over the frames),\n"
           "                  the peak memory and the settings used\n"
           "  --method M      fast (default: the paper's SH-precomputed transmission),\n"
           "                  reference (the same equations by brute force: the ruler)\n"
           "                  or first_light (reflection only) (render.method)\n"
           "  --spp N         reference: samples per integral (render.spp, default 64)\n"
           "  --aov NAME      write one part instead of the image: reflection,\n"
           "                  transmission, floor-sun, floor-sky, scatter-sun,\n"
           "                  scatter-sky, transmission-sun, transmission-sky, rock,\n"
           "                  water-mask or multiple (use .pfm for linear values)\n"
           "  --cache FILE    keep the precomputed fields in FILE: reused when every input\n"
           "                  they depend on is unchanged, else recomputed and rewritten\n"
           "  --samples S     S x S samples per pixel at the centres of its sub-cells,\n"
           "                  averaged: a box filter over the pixel (render.samples, 1..16,\n"
           "                  default 1); the time grows as S x S\n"
           "  --quality auto  choose the fast path's floor and volume grids, rays, SH\n"
           "                  bands and steps: the cheapest of five levels whose expected\n"
           "                  error of the transmitted light (a pilot at 64 pixels across,\n"
           "                  against the next level) is at most --max-error (default\n"
           "                  0.05, relative RMSE); says what it chose (docs/limits.md)\n"
           "  --arithmetic A  float, or fixed: each frame by the integer path of the\n"
           "                  fixed-point build (docs/fixed.md: flat or Gerstner waves,\n"
           "                  the fast path's single scattering); default %s\n",
           GR_FIXED ? "fixed where it renders the scene, else float (this is the\n"
                      "                  fixed-point build)"
                    : "float");
}

void cli_help_scene(void)
{
    printf("usage: grotto scene [SCENE] [--set section.key=value]...\n"
           "\n"
           "Prints SCENE (default: the built-in Blue Grotto), after any overrides, as a\n"
           "scene file with every key: a starting point for your own scenes.\n");
}

void cli_help_mesh(void)
{
    printf("usage: grotto mesh [SCENE] -o FILE.obj [--set section.key=value]...\n"
           "\n"
           "Writes the cave mesh of SCENE (default: the built-in cave) as Wavefront OBJ.\n");
}

/* Parses a non-negative decimal integer <= max. */
static int parse_uint(const char *s, unsigned long max, unsigned long *out)
{
    char *end = NULL;
    unsigned long v = 0;
    if (s == NULL || *s < '0' || *s > '9') {
        return 0;
    }
    v = strtoul(s, &end, 10);
    if (*end != '\0' || v > max) {
        return 0;
    }
    *out = v;
    return 1;
}

/* Shared argument handling: --set K=V and the positional SCENE. Returns 1
 * if argv[*i] was consumed (advancing *i past any value), 0 if it is not a
 * shared argument, -1 on a usage error (already reported, *code set). */
static int shared_arg(int argc, char **argv, int *i, cli_scene_opts *o, int *code)
{
    const char *a = argv[*i];
    if (strcmp(a, "--set") == 0) {
        if (*i + 1 >= argc) {
            *code = cli_usage("%s needs section.key=value", a);
            return -1;
        }
        if (o->n_sets == (int)(sizeof o->sets / sizeof o->sets[0])) {
            *code = cli_usage("too many %s options (at most 256)", a);
            return -1;
        }
        o->sets[o->n_sets++] = argv[++*i];
        return 1;
    }
    if (a[0] == '-' && a[1] != '\0') {
        return 0;
    }
    if (o->path != NULL) {
        *code = cli_usage("more than one scene file given ('%s')", a);
        return -1;
    }
    o->path = a;
    return 1;
}

/* Applies an option that stands for a scene key (--threads N is
 * render.threads=N); a bad value is reported as the option the user typed:
 * "--threads -1: out of range [0, 256]". */
static int set_override(gr_scene *s, const char *key, const char *value, const char *option,
                        const char *typed, gr_error *err)
{
    char buf[128];
    const char *why = NULL;
    snprintf(buf, sizeof buf, "%s=%s", key, value);
    if (gr_scene_set(s, buf, err) == GR_OK) {
        return 1;
    }
    /* gr_scene_set says "--set KEY=VALUE: why". */
    why = strstr(err->msg, ": ");
    if (why != NULL) {
        char tmp[sizeof err->msg];
        snprintf(tmp, sizeof tmp, "%s %.64s: %.160s", option, typed, why + 2);
        memcpy(err->msg, tmp, sizeof tmp);
    }
    return 0;
}

/* True if path ends in ext (case-insensitive). */
static int has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), m = strlen(ext), i = 0;
    if (n < m) {
        return 0;
    }
    for (i = 0; i < m; i++) {
        char c = path[n - m + i];
        if (c >= 'A' && c <= 'Z') {
            c = (char)(c - 'A' + 'a');
        }
        if (c != ext[i]) {
            return 0;
        }
    }
    return 1;
}

/* Parses a finite decimal number (strtod; the CLI never sets a locale). */
static int parse_num(const char *s, double *out)
{
    char *end = NULL;
    double v = 0.0;
    if (s == NULL || *s == '\0') {
        return 0;
    }
    v = strtod(s, &end);
    if (*end != '\0' || !(v - v == 0.0)) {
        return 0;
    }
    *out = v;
    return 1;
}

/* The file of frame number frame: a '%' in pattern is a printf format for
 * the number (e.g. "sea-%04d.png"); otherwise "-NNNN" goes before the
 * extension. 0 when the name does not fit. */
static int frame_name(const char *pattern, long frame, char *out, size_t cap)
{
    const char *pct = strchr(pattern, '%');
    const char *dot = strrchr(pattern, '.');
    int n = 0;
    if (pct != NULL) {
        /* Only one conversion, an integer one: anything else is refused
         * before any work by the caller. */
        char fmt[64];
        size_t k = (size_t)(pct - pattern);
        if (strlen(pattern) + 8 >= sizeof fmt + k) {
            return 0;
        }
        n = snprintf(out, cap, "%.*s", (int)k, pattern);
        if (n < 0 || (size_t)n >= cap) {
            return 0;
        }
        {
            const char *q = pct + 1;
            size_t fl = 0;
            while (*q >= '0' && *q <= '9' && fl < 8) {
                q++;
                fl++;
            }
            if (*q != 'd') {
                return 0;
            }
            memcpy(fmt, pct, (size_t)(q - pct));
            fmt[q - pct] = 'l';
            fmt[q - pct + 1] = 'd';
            fmt[q - pct + 2] = '\0';
            n += snprintf(out + n, cap - (size_t)n, fmt, frame);
            if ((size_t)n >= cap) {
                return 0;
            }
            n += snprintf(out + n, cap - (size_t)n, "%s", q + 1);
        }
    } else {
        size_t k = (dot != NULL) ? (size_t)(dot - pattern) : strlen(pattern);
        n = snprintf(out, cap, "%.*s-%04ld%s", (int)k, pattern, frame, pattern + k);
    }
    return n >= 0 && (size_t)n < cap;
}

/* The directory of the output must exist before the render starts, not only
 * when the image is written at its end (a '%' in it: not checked). Reports
 * as the write would, "FILE: cannot write into 'DIR': why" (exit 1). */
static int out_dir_ok(const char *out)
{
    char dir[GR_PATH_MAX];
    const char *sl = strrchr(out, '/');
    size_t n = 0;
    int r = 0;
    struct stat sb;
    if (sl == NULL) {
        return 1;
    }
    n = (sl == out) ? 1 : (size_t)(sl - out);
    if (n >= sizeof dir) {
        return 1;
    }
    memcpy(dir, out, n);
    dir[n] = '\0';
    if (strchr(dir, '%') != NULL) {
        return 1;
    }
    r = stat(dir, &sb);
    if (r != 0 || !S_ISDIR(sb.st_mode)) {
        int e = (r != 0) ? errno : ENOTDIR;
        fprintf(stderr, "grotto: %s: cannot write into '%s': %s\n", out, dir, strerror(e));
        return 0;
    }
    return 1;
}

/* The peak resident memory of the process (Linux's VmHWM), or 0. */
static unsigned long long peak_rss(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    unsigned long long kb = 0;
    while (f != NULL && fgets(line, sizeof line, f) != NULL) {
        if (strncmp(line, "VmHWM:", 6) == 0) {
            kb = strtoull(line + 6, NULL, 10);
            break;
        }
    }
    if (f != NULL) {
        fclose(f);
    }
    return kb * 1024ull;
}

/* The heap in use now (glibc 2.33+: mallinfo2's allocated bytes, in the
 * arenas and mmapped), or 0 where that is not known. --stats reports the
 * largest of its samples after the set-up and after every frame, when
 * every block of the render is live (the peak, but for the short-lived
 * blocks between samples: a PNG's encoding buffer, the OBJ reader's). */
static unsigned long long heap_now(void)
{
#if defined(__GLIBC__) && defined(__GLIBC_MINOR__) && (__GLIBC__ > 2 || __GLIBC_MINOR__ >= 33)
    struct mallinfo2 m = mallinfo2();
    return (unsigned long long)m.uordblks + (unsigned long long)m.hblkhd;
#else
    return 0;
#endif
}

/* --stats: key=value lines on stdout, times in the medians over frames. */
static unsigned long long heap_peak = 0;

static void heap_sample(void)
{
    unsigned long long h = heap_now();
    heap_peak = (h > heap_peak) ? h : heap_peak;
}

static void print_stats(FILE *o, const gr_scene *s, const gr_renderer_stats *rs, int threads,
                        int raster,
                        double t_sky, long n, double *t_frame, double *t_raster, double *t_shade,
                        double *t_write, double t_expo, double stops)
{
    const char *method = (s->render.method == GR_METHOD_FAST)        ? "fast"
                         : (s->render.method == GR_METHOD_REFERENCE) ? "reference"
                                                                     : "first_light";
    fprintf(o, "threads=%d\n", threads);
    fprintf(o, "width=%d\nheight=%d\nsamples=%d\n", s->image.width, s->image.height,
           s->render.samples);
    fprintf(o, "method=%s\nscattering=%s\nprimary=%s\n", method,
           s->render.multiple ? "multiple" : "single", raster ? "raster" : "raycast");
    fprintf(o, "floor_grid=%d %d\nvolume_grid=%d %d %d\nrays=%d\nsh_bands=%d\nsteps=%d\nspp=%d\n",
           s->render.floor_grid[0], s->render.floor_grid[1], s->render.volume_grid[0],
           s->render.volume_grid[1], s->render.volume_grid[2], s->render.rays,
           s->render.sh_bands, s->render.steps, s->render.spp);
    fprintf(o, "interpolation=%s\n", s->render.linear_reads ? "linear" : "walls");
    fprintf(o, "ms_grid=%d %d %d\nms_orders=%d\nms_steps=%d\ntransmission_tol=%g\n",
           s->render.ms_grid[0], s->render.ms_grid[1], s->render.ms_grid[2], s->render.ms_orders,
           s->render.ms_steps, (double)s->render.transmission_tol);
    fprintf(o, "cache=%s\n", rs->fields_loaded ? "loaded" : "none");
    fprintf(o, "precompute_s=%.4f\n", rs->precompute_s);
    fprintf(o, "multiple_scattering_s=%.4f\n", rs->ms_s);
    fprintf(o, "walls_s=%.4f\n", rs->walls_s);
    fprintf(o, "sun_map_s=%.4f\n", rs->sun_map_s);
    fprintf(o, "sky_light_s=%.4f\n", t_sky);
    fprintf(o, "water_light_s=%.4f\n", rs->water_light_s);
    fprintf(o, "frames=%ld\n", n);
    fprintf(o, "frame_ms=%.2f\n", 1000.0 * bench_median(t_frame, (int)n));
    fprintf(o, "raster_cpu_ms=%.2f\n", 1000.0 * bench_median(t_raster, (int)n));
    fprintf(o, "shade_cpu_ms=%.2f\n", 1000.0 * bench_median(t_shade, (int)n));
    fprintf(o, "write_ms=%.2f\n", 1000.0 * bench_median(t_write, (int)n));
    fprintf(o, "exposure_ms=%.2f\n", 1000.0 * t_expo);
    fprintf(o, "exposure_stops=%.3f\n", stops);
    fprintf(o, "renderer_bytes=%zu\n", rs->bytes);
    if (heap_peak > 0) {
        fprintf(o, "peak_heap_bytes=%llu\n", heap_peak);
    } else {
        fprintf(o, "peak_heap_bytes=unknown\n");
    }
    fprintf(o, "peak_rss_bytes=%llu\n", peak_rss());
}

/* The fast path's fields: from the cache file when it matches (keyed by
 * a hash of every input that changes them, gr_transport_key, and checked
 * in full by gr_cache_read), else precomputed and the file rewritten
 * (atomically). Anything but a perfect match is recomputed, never
 * trusted; a file that is not a grotto cache (FOREIGN) or cannot be read
 * is not overwritten. Failing to save is a notice, not an error. */
static void cli_fields(gr_renderer *r, const char *cache)
{
    gr_cache_section sec[GR_RENDER_SECTIONS];
    uint64_t key = 0;
    int n = gr_renderer_sections(r, sec, &key);
    if (n == 0) {
        return;
    }
    if (cache != NULL) {
        gr_cache_result why = GR_CACHE_OK;
        gr_error e;
        if (gr_cache_read(cache, key, sec, n, &why, &e) == GR_OK) {
            gr_renderer_fields_loaded(r);
            return;
        }
        if (why == GR_CACHE_FOREIGN || why == GR_CACHE_ERROR) {
            /* Not a grotto cache (perhaps the scene or an image, named by
             * mistake), or not readable (a directory, no permission): it
             * is left as it is, never overwritten. */
            fprintf(stderr, "grotto: %s; recomputing, without writing the cache\n", e.msg);
            cache = NULL;
        } else if (why != GR_CACHE_MISSING) {
            /* Even with --quiet: a cache that cannot be used is news. */
            fprintf(stderr, "grotto: %s; recomputing\n", e.msg);
        }
    }
    gr_renderer_precompute(r);
    if (cache != NULL) {
        gr_error e;
        if (gr_cache_write(cache, key, sec, n, &e) != GR_OK) {
            fprintf(stderr, "grotto: %s (the render goes on without a cache)\n", e.msg);
        }
    }
}

/* The 8-bit image, a band at a time: tone mapped (exposure in stops) into
 * the rows of a whole 8-bit image (rgb8, for a file), or into a band's
 * buffer written to stdout (rgb8 NULL). The float image is never whole. */
typedef struct eight_ctx {
    float stops;
    gr_tone tone;
    unsigned char *rgb8; /* the image's 3 w h bytes, or NULL: to stdout */
    unsigned char *band; /* stdout: one band's bytes */
    size_t cap;          /* the band buffer's bytes */
} eight_ctx;

static gr_status eight_band(void *user, const gr_image *rows, int y0, gr_error *err)
{
    eight_ctx *c = (eight_ctx *)user;
    size_t n = (size_t)rows->width * (size_t)rows->height * 3u;
    if (c->rgb8 != NULL) {
        gr_image_to_srgb8_tone(rows, c->stops, c->tone,
                               c->rgb8 + ((size_t)y0 * (size_t)rows->width * 3u));
        return GR_OK;
    }
    if (n > c->cap) {
        return gr_error_set(err, GR_ERANGE, "-: a band larger than its buffer");
    }
    gr_image_to_srgb8_tone(rows, c->stops, c->tone, c->band);
    if (fwrite(c->band, 1, n, stdout) != n) {
        return gr_error_set(err, GR_EIO, "-: cannot write the image to stdout");
    }
    return GR_OK;
}

/* A frame by the integer path into img's memory (12 bytes a pixel, as
 * 3 x 32-bit radiance), then to name (NULL: stdout): PFM as float
 * radiance, else 8 bits by gr_fx_tonemap, exposed automatically first if
 * auto (the stops go to *stops). */
static gr_status fixed_frame(gr_fx *fx, gr_image *img, const char *name, int auto_exp,
                             float *stops, cli_progress_hooked *hook, gr_error *err)
{
    int done = 0;
    size_t n = (size_t)fx->width * (size_t)fx->height * 3u, i = 0;
    int nb = (fx->height + 15) / 16, b = 0, failed = 0;
    uint32_t *rad = (uint32_t *)(void *)img->rgb; /* only through rad until converted */
    uint8_t *rgb8 = NULL;
    gr_status st = GR_OK;
    cli_progress_hook(hook, "rendering", 0.0);
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 1)
#endif
    for (b = 0; b < nb; b++) {
        int y0 = 16 * b, y1 = (y0 + 16 < fx->height) ? y0 + 16 : fx->height, d = 0;
        void *scratch = malloc(gr_fx_scratch_bytes(fx));
        if (scratch == NULL) {
            failed = 1; /* out of memory: reported below */
        } else {
            gr_fx_rows(fx, y0, y1, rad + ((size_t)y0 * (size_t)fx->width * 3u), scratch);
        }
        free(scratch);
#if GR_OPENMP
#pragma omp atomic capture
#endif
        d = ++done;
        cli_progress_hook(hook, "rendering", (double)d / (double)(nb + 1));
    }
    cli_progress_hook(hook, "rendering", 1.0);
    if (failed) {
        return gr_error_set(err, GR_ENOMEM, "out of memory for the fixed-point rows");
    }
    if (name != NULL && has_ext(name, ".pfm")) {
        /* 2^-rs exactly, then each value in place (memcpy: no aliasing) */
        float sc = 1.0f;
        for (i = 0; i < (size_t)fx->rs; i++) {
            sc *= 0.5f;
        }
        for (i = 0; i < n; i++) {
            uint32_t u = 0;
            float v = 0.0f;
            memcpy(&u, &rad[i], sizeof u);
            v = (float)u * sc;
            memcpy(&img->rgb[i], &v, sizeof v);
        }
        return gr_image_write_tone(name, img, 0.0f, GR_TONE_CLAMP, err);
    }
    if (auto_exp) {
        int32_t s = gr_fx_auto_stops(fx, rad, n / 3u);
        gr_fx_set_stops(fx, s);
        *stops = (float)s / 65536.0f;
    }
    rgb8 = (uint8_t *)cli_malloc(n);
    if (rgb8 == NULL) {
        return gr_error_set(err, GR_ENOMEM, "out of memory for the 8-bit image");
    }
    gr_fx_tonemap(fx, rad, n, rgb8);
    if (name == NULL) {
        int ok = (printf("P6\n%d %d\n255\n", fx->width, fx->height) > 0) &&
                 fwrite(rgb8, 1, n, stdout) == n && fflush(stdout) == 0;
        st = ok ? GR_OK : gr_error_set(err, GR_EIO, "-: cannot write the image to stdout");
    } else {
        st = gr_image_write_rgb8(name, rgb8, fx->width, fx->height, err);
    }
    free(rgb8);
    return st;
}

/* The frame at time t as PPM on stdout, band by band. */
static gr_status stream_ppm(gr_renderer *r, double t, const gr_scene *s, float stops,
                            gr_error *err)
{
    eight_ctx c;
    gr_status st = GR_OK;
    c.stops = stops;
    c.tone = (gr_tone)s->image.tone;
    c.rgb8 = NULL;
    c.cap = (size_t)s->image.width * (size_t)gr_renderer_band_rows(r) * 3u;
    c.band = (unsigned char *)cli_malloc(c.cap);
    if (c.band == NULL) {
        return gr_error_set(err, GR_ENOMEM, "out of memory for a band of the image");
    }
    if (printf("P6\n%d %d\n255\n", s->image.width, s->image.height) < 0) {
        st = gr_error_set(err, GR_EIO, "-: cannot write the image to stdout");
    }
    if (st == GR_OK) {
        st = gr_renderer_frame_bands(r, t, eight_band, &c, err);
        heap_sample(); /* with the band buffer */
    }
    if (st == GR_OK && fflush(stdout) != 0) {
        st = gr_error_set(err, GR_EIO, "-: cannot write the image to stdout");
    }
    free(c.band);
    return st;
}

/* The automatic exposure's pass: the frame rendered once for its
 * log-average alone, band by band (gr_exposure_add in order from the top:
 * the bits of gr_image_auto_exposure on the whole image). The image is
 * then rendered again, the same bits, and tone mapped as it comes: one
 * frame's time more, once, instead of the whole float image in memory. */
static gr_status expo_band(void *user, const gr_image *rows, int y0, gr_error *err)
{
    (void)y0;
    (void)err;
    gr_exposure_add((gr_exposure_sum *)user, rows);
    return GR_OK;
}

static gr_status exposure_pass(gr_renderer *r, double t, float *stops, gr_error *err)
{
    gr_exposure_sum acc;
    gr_status st = GR_OK;
    acc.sum = 0.0;
    acc.count = 0;
    st = gr_renderer_frame_bands(r, t, expo_band, &acc, err);
    if (st == GR_OK) {
        (void)gr_exposure_stops(&acc, stops);
    }
    return st;
}

/* The 8-bit image in *buf (PPM: its header first) as a file. */
static gr_status write_eight(const char *name, const gr_scene *s, unsigned char *buf, size_t hl,
                             size_t n, gr_error *err)
{
    unsigned char *png = NULL;
    size_t size = 0;
    gr_status st = GR_OK;
    if (has_ext(name, ".ppm")) {
        st = gr_write_file_atomic(name, buf, hl + n, err);
    } else {
        st = gr_png_encode_rgb8(s->image.width, s->image.height, buf + hl, cli_allocator(), &png,
                                &size, err);
        if (st == GR_OK) {
            st = gr_write_file_atomic(name, png, size, err);
        }
        free(png);
    }
    if (st != GR_OK && strncmp(err->msg, "image: ", 7) == 0) {
        /* the encoder names "image:"; say which file it was for */
        char tmp[sizeof err->msg];
        memcpy(tmp, err->msg + 7, sizeof tmp - 7);
        tmp[sizeof tmp - 8] = '\0';
        gr_error_set(err, st, "%s: %s", name, tmp);
    }
    return st;
}

int cli_render(int argc, char **argv)
{
    cli_scene_opts o;
    const char *out = "grotto.png";
    const char *size = NULL, *threads = NULL, *seed = NULL, *primary = "raster";
    const char *time_s = NULL, *frames_s = NULL, *fps_s = NULL;
    const char *method = NULL, *spp = NULL, *aov = NULL, *cache = NULL, *samples = NULL;
    const char *arith = NULL, *quality = NULL, *max_error = NULL;
    double max_err = 0.05;
    cli_quality qual;
    int fixed = GR_FIXED ? -1 : 0; /* -1: fixed where the integer path renders the scene */
    gr_fx fx;
    void *fxmem = NULL;
    gr_renderer rd;
    gr_renderer_desc desc;
    cli_progress_hooked hook;
    void *rmem = NULL;
    int aov_i = 0;
    int quiet = 0, code = 0, i = 0, n_threads = 1, raster = 0, have_stops = 0, stats = 0;
    int to_stdout = 0, pfm = 0;
    unsigned char *rgb8 = NULL; /* an 8-bit file's image (PPM: after its header) */
    size_t rgb8_head = 0, rgb8_n = 0;
    double t_expo = 0;
    double t_sky = 0, *t_frame = NULL, *t_raster = NULL, *t_shade = NULL, *t_write = NULL;
    long n_done = 0;
    float stops = 0.0f;
    long f_first = 0, f_last = 0, f = 0;
    double t0 = 0.0, fps = 25.0;
    gr_scene scene;
    gr_error err;
    cli_world w;
    gr_image img;
    gr_status st = GR_OK;

    memset(&o, 0, sizeof o);
    memset(&desc, 0, sizeof desc);
    memset(&hook, 0, sizeof hook);
    gr_error_clear(&err);
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        int r = 0;
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            cli_help_render();
            return 0;
        }
        if (strcmp(a, "--quiet") == 0 || strcmp(a, "-q") == 0) {
            quiet = 1;
            continue;
        }
        if (strcmp(a, "--stats") == 0) {
            stats = 1;
            continue;
        }
        if (strcmp(a, "-o") == 0 || strcmp(a, "--size") == 0 || strcmp(a, "--threads") == 0 ||
            strcmp(a, "--seed") == 0 || strcmp(a, "--primary") == 0 || strcmp(a, "--time") == 0 ||
            strcmp(a, "--frames") == 0 || strcmp(a, "--fps") == 0 || strcmp(a, "--method") == 0 ||
            strcmp(a, "--spp") == 0 || strcmp(a, "--aov") == 0 || strcmp(a, "--cache") == 0 ||
            strcmp(a, "--samples") == 0 || strcmp(a, "--arithmetic") == 0 ||
            strcmp(a, "--quality") == 0 || strcmp(a, "--max-error") == 0) {
            const char *v = NULL;
            if (i + 1 >= argc) {
                return cli_usage("%s needs a value", a);
            }
            v = argv[++i];
            if (strcmp(a, "-o") == 0) {
                out = v;
            } else if (strcmp(a, "--size") == 0) {
                size = v;
            } else if (strcmp(a, "--threads") == 0) {
                threads = v;
            } else if (strcmp(a, "--seed") == 0) {
                seed = v;
            } else if (strcmp(a, "--primary") == 0) {
                primary = v;
            } else if (strcmp(a, "--time") == 0) {
                time_s = v;
            } else if (strcmp(a, "--frames") == 0) {
                frames_s = v;
            } else if (strcmp(a, "--method") == 0) {
                method = v;
            } else if (strcmp(a, "--spp") == 0) {
                spp = v;
            } else if (strcmp(a, "--aov") == 0) {
                aov = v;
            } else if (strcmp(a, "--cache") == 0) {
                cache = v;
            } else if (strcmp(a, "--samples") == 0) {
                samples = v;
            } else if (strcmp(a, "--arithmetic") == 0) {
                arith = v;
            } else if (strcmp(a, "--quality") == 0) {
                quality = v;
            } else if (strcmp(a, "--max-error") == 0) {
                max_error = v;
            } else {
                fps_s = v;
            }
            continue;
        }
        r = shared_arg(argc, argv, &i, &o, &code);
        if (r < 0) {
            return code;
        }
        if (r == 0) {
            return cli_usage("unknown option '%s' for render", a);
        }
    }

    /* Check the options and the output format before any work. */
    memset(&qual, 0, sizeof qual);
    qual.level = -1;
    if (quality != NULL && strcmp(quality, "auto") != 0 && strcmp(quality, "manual") != 0) {
        return cli_usage("--quality '%s': expected auto or manual", quality);
    }
    if (max_error != NULL) {
        if (quality == NULL || strcmp(quality, "auto") != 0) {
            return cli_usage("--max-error needs --quality auto%s", "");
        }
        if (!parse_num(max_error, &max_err) || !(max_err > 0.0) || max_err > 10.0) {
            return cli_usage("--max-error '%s': expected a relative error in (0, 10], e.g. 0.05",
                             max_error);
        }
    }
    if (arith != NULL) {
        if (strcmp(arith, "fixed") == 0 || strcmp(arith, "float") == 0) {
            fixed = (strcmp(arith, "fixed") == 0);
        } else {
            return cli_usage("--arithmetic '%s': expected float or fixed", arith);
        }
    }
    if (strcmp(primary, "raster") == 0) {
        raster = 1;
    } else if (strcmp(primary, "raycast") != 0) {
        return cli_usage("--primary '%s': expected raycast or raster", primary);
    }
    if (aov != NULL) {
        aov_i = gr_aov_from_name(aov);
        if (aov_i < 0) {
            return cli_usage("--aov '%s': expected beauty, reflection, transmission, floor-sun, "
                             "floor-sky, scatter-sun, scatter-sky, transmission-sun, "
                             "transmission-sky, rock, water-mask or multiple",
                             aov);
        }
    }
    if (time_s != NULL && !parse_num(time_s, &t0)) {
        return cli_usage("--time '%s': expected a number of seconds", time_s);
    }
    if (fps_s != NULL && (!parse_num(fps_s, &fps) || !(fps > 0.0) || fps > 1e6)) {
        return cli_usage("--fps '%s': expected a number of frames per second in (0, 1e6]", fps_s);
    }
    if (frames_s != NULL) {
        char *end = NULL;
        f_first = strtol(frames_s, &end, 10);
        if (end == frames_s || *end != ':' || f_first < 0) {
            return cli_usage("--frames '%s': expected FIRST:LAST, e.g. 0:99", frames_s);
        }
        {
            const char *b = end + 1;
            f_last = strtol(b, &end, 10);
            if (end == b || *end != '\0' || f_last > 999999) {
                return cli_usage("--frames '%s': expected FIRST:LAST, e.g. 0:99", frames_s);
            }
            if (f_last < f_first) {
                return cli_usage("--frames '%s': the last frame is before the first", frames_s);
            }
        }
    } else if (fps_s != NULL) {
        return cli_usage("--fps needs --frames%s", "");
    }
    to_stdout = (strcmp(out, "-") == 0);
    if (to_stdout && frames_s != NULL) {
        return cli_usage("-o -: one image to stdout, not --frames%s", "");
    }
    if (!to_stdout && !has_ext(out, ".png") && !has_ext(out, ".ppm") && !has_ext(out, ".pfm")) {
        return cli_usage("%s: unknown image format (use .png, .ppm or .pfm, or - for PPM on stdout)",
                         out);
    }
    if (has_ext(out, ".png") && !gr_png_available()) {
        return cli_usage("%s: PNG output needs stb_image_write (Debian package libstb-dev); "
                         "rebuild with it installed, or write .ppm or .pfm", out);
    }
    if (frames_s != NULL) {
        char probe[GR_PATH_MAX];
        if (!frame_name(out, f_last, probe, sizeof probe)) {
            return cli_usage("%s: with --frames, a '%%' in -o must be one %%d (e.g. sea-%%04d.png)",
                             out);
        }
    }

    if (!to_stdout && !out_dir_ok(out)) {
        return EXIT_RUNTIME;
    }

    st = cli_load_scene(&o, &scene, &err);
    if (st == GR_OK && size != NULL) {
        const char *x = strchr(size, 'x');
        unsigned long wv = 0, hv = 0;
        char wbuf[32];
        if (x == NULL || (size_t)(x - size) >= sizeof wbuf) {
            return cli_usage("--size '%s': expected WIDTHxHEIGHT, e.g. 640x480", size);
        }
        memcpy(wbuf, size, (size_t)(x - size));
        wbuf[x - size] = '\0';
        if (!parse_uint(wbuf, 1000000000ul, &wv) || !parse_uint(x + 1, 1000000000ul, &hv)) {
            return cli_usage("--size '%s': expected WIDTHxHEIGHT, e.g. 640x480", size);
        }
        snprintf(wbuf, sizeof wbuf, "%lu", wv);
        if (!set_override(&scene, "image.width", wbuf, "--size", size, &err)) {
            st = err.code;
        } else {
            snprintf(wbuf, sizeof wbuf, "%lu", hv);
            if (!set_override(&scene, "image.height", wbuf, "--size", size, &err)) {
                st = err.code;
            }
        }
    }
    if (st == GR_OK && threads != NULL &&
        !set_override(&scene, "render.threads", threads, "--threads", threads, &err)) {
        st = err.code;
    }
    if (st == GR_OK && seed != NULL &&
        !set_override(&scene, "render.seed", seed, "--seed", seed, &err)) {
        st = err.code;
    }
    if (st == GR_OK && method != NULL &&
        !set_override(&scene, "render.method", method, "--method", method, &err)) {
        st = err.code;
    }
    if (st == GR_OK && spp != NULL && !set_override(&scene, "render.spp", spp, "--spp", spp, &err)) {
        st = err.code;
    }
    if (st == GR_OK && samples != NULL &&
        !set_override(&scene, "render.samples", samples, "--samples", samples, &err)) {
        st = err.code;
    }
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }
    st = cli_load_files(&scene, &w, &err);
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }
    if (quality != NULL && strcmp(quality, "auto") == 0) {
        int qt = 1;
#if GR_OPENMP
        qt = (scene.render.threads > 0) ? scene.render.threads : omp_get_max_threads();
#endif
        if (scene.render.method != GR_METHOD_FAST) {
            cli_free_world(&w);
            return cli_usage("--quality auto chooses the fast path's precompute; it does not "
                             "apply to --method %s",
                             (scene.render.method == GR_METHOD_REFERENCE) ? "reference"
                                                                          : "first_light");
        }
        st = cli_quality_auto(&scene, &w, max_err, qt, &qual, &err);
        if (st != GR_OK) {
            cli_free_world(&w);
            return cli_fail(st, err.msg);
        }
        if (!quiet) {
            fprintf(stderr,
                    "grotto: quality auto: level %d of %d (floor %dx%d, volume %dx%dx%d, %d rays, "
                    "%d bands, %d steps), expected error %.3g%s (pilot %dx%d against the next level, "
                    "%.1f s)\n",
                    qual.level + 1, qual.n_levels, scene.render.floor_grid[0],
                    scene.render.floor_grid[1], scene.render.volume_grid[0],
                    scene.render.volume_grid[1], scene.render.volume_grid[2], scene.render.rays,
                    scene.render.sh_bands, scene.render.steps, qual.expected,
                    qual.met ? "" : ", over --max-error: the finest level", qual.pilot_w,
                    qual.pilot_h, qual.pilot_s);
        }
    }

#if GR_OPENMP
    n_threads = (scene.render.threads > 0) ? scene.render.threads : omp_get_max_threads();
#endif
    img.width = scene.image.width;
    img.height = scene.image.height;
    img.rgb = NULL;
    /* Only PFM needs the whole float image. 8-bit output is tone mapped
     * band by band as the frame is rendered: to stdout as it comes, or
     * into the 8-bit image of a file (with auto exposure after a first
     * pass for the exposure alone, exposure_pass). */
    pfm = !to_stdout && has_ext(out, ".pfm");
    /* the fixed-point frame's radiance, 12 bytes a pixel, lives there too */
    {
        /* Checked products: 16384 x 16384 x 12 bytes overflows a 32-bit
         * size_t. */
        size_t px = 0, ib = 0;
        if (!cli_mul((size_t)img.width, (size_t)img.height, &px) ||
            !cli_mul(px, 3u * sizeof(float), &ib)) {
            cli_free_world(&w);
            return cli_fail(GR_ERANGE, "the image is too large for this machine's address space");
        }
        if (pfm || fixed) {
            img.rgb = (float *)cli_malloc(ib);
            if (img.rgb == NULL) {
                cli_free_world(&w);
                return cli_fail(GR_ENOMEM, "out of memory for the image");
            }
        }
        if (!pfm && !to_stdout && fixed != 1) {
            char head[64];
            rgb8_n = 3u * px;
            rgb8_head = has_ext(out, ".ppm") ? gr_ppm_header(img.width, img.height, head) : 0;
            rgb8 = (unsigned char *)cli_malloc(rgb8_head + rgb8_n);
            if (rgb8 == NULL) {
                cli_free_world(&w);
                return cli_fail(GR_ENOMEM, "out of memory for the image");
            }
            memcpy(rgb8, head, rgb8_head);
        }
    }
    /* The whole pipeline is the library's (grotto/render.h): the CLI gives
     * it the files it loaded, its memory, OpenMP and a progress line, and
     * keeps the cache file. */
    desc.scene = &scene;
    desc.mesh = (!scene.cave.builtin && !scene.cave.none) ? &w.mesh : NULL;
    desc.envmap = (scene.sky.kind == GR_SKY_ENVMAP) ? &w.envmap : NULL;
    desc.primary = raster ? GR_PRIMARY_RASTER : GR_PRIMARY_RAYCAST;
    desc.aov = (gr_aov)aov_i;
    desc.threads = cli_threads(&n_threads);
    hook.quiet = quiet;
    desc.progress = cli_progress_hook;
    desc.progress_user = &hook;
    desc.clock = cli_now;
    {
        size_t bytes = 0;
        st = gr_renderer_size(&desc, &bytes, &err);
        if (st == GR_OK) {
            rmem = cli_alloc16(bytes);
            if (rmem == NULL) {
                st = gr_error_set(&err, GR_ENOMEM, "out of memory for the renderer (%zu bytes)",
                                  bytes);
            }
        }
        if (st == GR_OK) {
            st = gr_renderer_init(&rd, &desc, rmem, bytes, &err);
        }
    }
    if (st == GR_OK && scene.render.method != GR_METHOD_FIRST_LIGHT) {
        gr_error note;
        if (gr_transport_advise(&scene, &rd.mesh, &note)) {
            fprintf(stderr, "grotto: notice: %s\n", note.msg);
        }
    }
    if (st == GR_OK) {
        cli_fields(&rd, cache);
    }
    if (st == GR_OK) {
        size_t nf = (size_t)(f_last - f_first + 1);
        if (frames_s == NULL) {
            nf = 1;
        }
        if (stats) {
            t_frame = (double *)cli_calloc(nf, sizeof(double));
            t_raster = (double *)cli_calloc(nf, sizeof(double));
            t_shade = (double *)cli_calloc(nf, sizeof(double));
            t_write = (double *)cli_calloc(nf, sizeof(double));
            if (t_frame == NULL || t_raster == NULL || t_shade == NULL || t_write == NULL) {
                stats = 0; /* the render goes on without them */
            }
        }
        gr_renderer_prepare(&rd);
        if (fixed) {
            /* the integers of the per-frame path, converted once */
            size_t fb = 0;
            st = gr_fx_size(&rd, &fb, &err);
            if (st != GR_OK && fixed < 0) {
                /* the fixed-point build's default: float where integers
                 * do not render the scene (the reference, multiple
                 * scattering, the spectral ocean) */
                if (!quiet) {
                    fprintf(stderr, "grotto: notice: %s: rendering in float\n", err.msg);
                }
                fixed = 0;
                st = GR_OK;
            } else if (st == GR_OK) {
                fxmem = cli_malloc(fb);
                st = (fxmem == NULL) ? gr_error_set(&err, GR_ENOMEM, "out of memory for the fixed-point state (%zu bytes)", fb)
                                     : gr_fx_init(&fx, &rd, (float)scene.image.exposure,
                                                  (gr_tone)scene.image.tone, fxmem, fb, &err);
            }
            if (st != GR_OK) {
                code = cli_fail(st, err.msg);
                f_last = f_first - 1; /* no frame */
            }
        }
        heap_sample();
        t_sky = rd.stats.sky_light_s;
        if (frames_s == NULL) {
            f_first = f_last = 0;
        }
        /* A number is used as it is; auto is computed on the first frame
         * rendered (frame A of --frames A:B) and kept for the others, so a
         * sequence does not flicker (docs/scene.md). */
        stops = (float)scene.image.exposure;
        have_stops = !scene.image.exposure_auto || has_ext(out, ".pfm");
        for (f = f_first; f <= f_last && code == 0; f++) {
            char name[GR_PATH_MAX];
            double t = (frames_s != NULL) ? ((double)f / fps) : t0;
            if (frames_s != NULL) {
                (void)frame_name(out, f, name, sizeof name);
            } else {
                snprintf(name, sizeof name, "%s", out);
            }
            double tf = cli_now(), tw = 0;
            /* the integer path: its own exposure, its own 8 bits */
            if (fixed) {
                gr_fx_set_time(&fx, (int32_t)((t < 0.0) ? 0.0 : ((t > 32767.0) ? 32767.0 : t) * 65536.0));
                st = fixed_frame(&fx, &img, to_stdout ? NULL : name,
                                 (!have_stops && desc.aov != GR_AOV_WATER_MASK), &stops, &hook, &err);
                have_stops = 1;
                heap_sample();
                if (stats) {
                    t_frame[n_done] = cli_now() - tf;
                    t_write[n_done++] = 0.0; /* inside the frame */
                }
                if (st != GR_OK) {
                    fprintf(stderr, "grotto: %s\n", err.msg);
                    code = EXIT_RUNTIME;
                }
                continue;
            }
            if (!have_stops) {
                /* The water mask is 0 or 1: shown as it is. */
                if (desc.aov != GR_AOV_WATER_MASK) {
                    st = exposure_pass(&rd, t, &stops, &err);
                    heap_sample();
                    t_expo = cli_now() - tf;
                    tf = cli_now();
                    if (st != GR_OK) {
                        code = cli_fail(st, err.msg);
                        break;
                    }
                }
                have_stops = 1;
                if (hook.p.enabled) {
                    fprintf(stderr, "grotto: exposure auto: %.2f stops%s\n", (double)stops,
                            (frames_s != NULL) ? ", from the first frame, for every frame" : "");
                }
            }
            if (to_stdout) {
                st = stream_ppm(&rd, t, &scene, stops, &err); /* samples the heap itself */
                tw = cli_now();
                if (stats) {
                    t_frame[n_done] = tw - tf;
                    t_raster[n_done] = rd.stats.raster_s;
                    t_shade[n_done] = rd.stats.shade_s;
                    t_write[n_done++] = 0.0; /* inside the frame */
                }
                if (st == GR_EIO) {
                    /* the input was fine: a runtime failure, as for a file */
                    fprintf(stderr, "grotto: %s\n", err.msg);
                    code = EXIT_RUNTIME;
                } else if (st != GR_OK) {
                    code = cli_fail(st, err.msg);
                }
                break;
            }
            if (pfm) {
                st = gr_renderer_frame(&rd, t, &img, &err);
            } else {
                eight_ctx c;
                c.stops = stops;
                c.tone = (gr_tone)scene.image.tone;
                c.rgb8 = rgb8 + rgb8_head;
                c.band = NULL;
                c.cap = 0;
                st = gr_renderer_frame_bands(&rd, t, eight_band, &c, &err);
            }
            heap_sample();
            if (stats) {
                t_frame[n_done] = cli_now() - tf;
                t_raster[n_done] = rd.stats.raster_s;
                t_shade[n_done] = rd.stats.shade_s;
            }
            if (st != GR_OK) {
                code = cli_fail(st, err.msg);
                break;
            }
            if (f == f_last) {
                /* The renderer is done (its stats are in rd, not in the
                 * block): the encoding's buffers need not sit on top of
                 * it. */
                free(rmem);
                rmem = NULL;
            }
            tw = cli_now();
            st = pfm ? gr_image_write_tone(name, &img, stops, (gr_tone)scene.image.tone, &err)
                     : write_eight(name, &scene, rgb8, rgb8_head, rgb8_n, &err);
            if (stats) {
                t_write[n_done++] = cli_now() - tw;
            }
            if (st != GR_OK) {
                /* The input was fine; failing to write the output is a
                 * runtime failure. */
                fprintf(stderr, "grotto: %s\n", err.msg);
                code = EXIT_RUNTIME;
            }
        }
    } else {
        code = cli_fail(st, err.msg);
    }
    if (stats && code == 0 && n_done > 0) {
        /* with -o -, stdout carries the image: the stats go to stderr */
        if (qual.level >= 0) {
            FILE *qo = to_stdout ? stderr : stdout;
            fprintf(qo, "quality=auto\nquality_max_error=%g\nquality_level=%d\nquality_levels=%d\n",
                    qual.max_error, qual.level + 1, qual.n_levels);
            fprintf(qo, "quality_expected_error=%.4f\nquality_met=%d\n", qual.expected, qual.met);
            fprintf(qo, "quality_pilot_s=%.3f\n", qual.pilot_s);
        }
        print_stats(to_stdout ? stderr : stdout, &scene, &rd.stats, n_threads, raster, t_sky,
                    n_done, t_frame, t_raster, t_shade, t_write, t_expo, (double)stops);
        fprintf(to_stdout ? stderr : stdout, "arithmetic=%s\n", fixed ? "fixed" : "float");
    }
    free(t_frame);
    free(t_raster);
    free(t_shade);
    free(t_write);
    free(rmem);
    free(fxmem);
    free(img.rgb);
    free(rgb8);
    cli_free_world(&w);
    return code;
}

int cli_scene(int argc, char **argv)
{
    cli_scene_opts o;
    gr_scene scene;
    gr_error err;
    int i = 0, code = 0;
    size_t n = 0;
    char *buf = NULL;
    gr_status st = GR_OK;

    memset(&o, 0, sizeof o);
    for (i = 1; i < argc; i++) {
        int r = 0;
        if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
            cli_help_scene();
            return 0;
        }
        r = shared_arg(argc, argv, &i, &o, &code);
        if (r < 0) {
            return code;
        }
        if (r == 0) {
            return cli_usage("unknown option '%s' for scene", argv[i]);
        }
    }
    st = cli_load_scene(&o, &scene, &err);
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }
    n = gr_scene_format(&scene, NULL, 0);
    buf = (char *)cli_malloc(n + 1);
    if (buf == NULL) {
        return cli_fail(GR_ENOMEM, "out of memory");
    }
    gr_scene_format(&scene, buf, n + 1);
    fwrite(buf, 1, n, stdout);
    free(buf);
    return (fflush(stdout) == 0) ? 0 : EXIT_RUNTIME;
}

int cli_mesh(int argc, char **argv)
{
    cli_scene_opts o;
    const char *out = NULL;
    gr_scene scene;
    gr_error err;
    cli_world w;
    int i = 0, code = 0;
    gr_status st = GR_OK;

    memset(&o, 0, sizeof o);
    for (i = 1; i < argc; i++) {
        int r = 0;
        if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
            cli_help_mesh();
            return 0;
        }
        if (strcmp(argv[i], "-o") == 0) {
            if (i + 1 >= argc) {
                return cli_usage("%s needs a file name", argv[i]);
            }
            out = argv[++i];
            continue;
        }
        r = shared_arg(argc, argv, &i, &o, &code);
        if (r < 0) {
            return code;
        }
        if (r == 0) {
            return cli_usage("unknown option '%s' for mesh", argv[i]);
        }
    }
    if (out == NULL) {
        return cli_usage("mesh needs -o FILE.obj%s", "");
    }
    st = cli_load_scene(&o, &scene, &err);
    if (st == GR_OK && scene.cave.none) {
        return cli_usage("the scene has no cave (cave.mesh = none)%s", "");
    }
    if (st == GR_OK) {
        st = cli_load_world(&scene, &w, &err);
    }
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }
    st = gr_obj_write(out, &w.mesh, &err);
    cli_free_world(&w);
    if (st != GR_OK) {
        fprintf(stderr, "grotto: %s\n", err.msg);
        return EXIT_RUNTIME;
    }
    return 0;
}
