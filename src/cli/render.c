/*
 * render.c - `grotto render`, `grotto scene` and `grotto mesh`.
 *
 * render: load the scene and what it points at, precompute the per-vertex
 * sky light, render every row (OpenMP over rows when built with OPENMP=1;
 * rows are independent, so the image has the same bits for any thread
 * count), then write the image atomically: an interrupted or failed render
 * leaves no partial file.
 */
#include "cli.h"
#include "grotto/shade.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if GR_OPENMP
#include <omp.h>
#endif

void cli_help_render(void)
{
    printf("usage: grotto render [SCENE] [-o FILE] [--size WxH] [--threads N] [--seed N]\n"
           "                     [--set section.key=value]... [--quiet]\n"
           "\n"
           "Renders SCENE (a scene file, docs/scene.md; default: the built-in Blue Grotto).\n"
           "\n"
           "  -o FILE         output image; the extension picks the format: .png (8-bit,\n"
           "                  tone mapped), .ppm (8-bit P6, tone mapped) or .pfm (linear\n"
           "                  float radiance); default grotto.png\n"
           "  --size WxH      image size in pixels (image.width, image.height)\n"
           "  --threads N     threads, 0 = all cores (render.threads)\n"
           "  --seed N        seed of the deterministic sampling (render.seed)\n"
           "  --set K=V       override any scene key, e.g. --set water.depth=5; repeatable,\n"
           "                  applied in order after the scene file\n"
           "  --quiet         no progress line (it is shown only when stderr is a terminal)\n");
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

int cli_render(int argc, char **argv)
{
    cli_scene_opts o;
    const char *out = "grotto.png";
    const char *size = NULL, *threads = NULL, *seed = NULL;
    int quiet = 0, code = 0, i = 0, n_threads = 1;
    gr_scene scene;
    gr_error err;
    cli_world w;
    gr_first_light fl;
    gr_image img;
    gr_vec3 *normals = NULL;
    gr_real *skyvis = NULL;
    cli_progress prog;
    gr_status st = GR_OK;
    int rows_done = 0;

    memset(&o, 0, sizeof o);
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
        if (strcmp(a, "-o") == 0 || strcmp(a, "--size") == 0 || strcmp(a, "--threads") == 0 ||
            strcmp(a, "--seed") == 0) {
            if (i + 1 >= argc) {
                return cli_usage("%s needs a value", a);
            }
            if (a[1] == 'o') {
                out = argv[++i];
            } else if (a[2] == 's' && a[3] == 'i') {
                size = argv[++i];
            } else if (a[2] == 't') {
                threads = argv[++i];
            } else {
                seed = argv[++i];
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

    /* Check the output format before any work. */
    if (!has_ext(out, ".png") && !has_ext(out, ".ppm") && !has_ext(out, ".pfm")) {
        return cli_usage("%s: unknown image format (use .png, .ppm or .pfm)", out);
    }
    if (has_ext(out, ".png") && !gr_png_available()) {
        return cli_usage("%s: PNG output needs stb_image_write (Debian package libstb-dev); "
                         "rebuild with it installed, or write .ppm or .pfm", out);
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
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }
    st = cli_load_world(&scene, &w, &err);
    if (st != GR_OK) {
        return cli_fail(st, err.msg);
    }

#if GR_OPENMP
    n_threads = (scene.render.threads > 0) ? scene.render.threads : omp_get_max_threads();
#endif
    img.width = scene.image.width;
    img.height = scene.image.height;
    img.rgb = (float *)malloc(sizeof(float) * 3u * (size_t)img.width * (size_t)img.height);
    normals = (gr_vec3 *)malloc(sizeof(gr_vec3) * ((size_t)w.mesh.n_verts + 1u));
    skyvis = (gr_real *)malloc(sizeof(gr_real) * 6u * ((size_t)w.mesh.n_verts + 1u));
    if (img.rgb == NULL || normals == NULL || skyvis == NULL) {
        free(img.rgb);
        free(normals);
        free(skyvis);
        cli_free_world(&w);
        return cli_fail(GR_ENOMEM, "out of memory for the image");
    }
    st = gr_fl_init(&fl, &scene, &w.mesh, w.bvh, &w.sky, img.width, img.height, normals, skyvis,
                    &err);
    if (st == GR_OK) {
        int n_verts = (int)w.mesh.n_verts, v = 0, y = 0;
        cli_progress_begin(&prog, "sky light", quiet);
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 8) num_threads(n_threads)
#endif
        for (v = 0; v < n_verts; v++) {
            gr_fl_prepare_range(&fl, (uint32_t)v, (uint32_t)v + 1u);
        }
        cli_progress_end(&prog);
        cli_progress_begin(&prog, "rendering", quiet);
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(n_threads)
#endif
        for (y = 0; y < img.height; y++) {
            int done = 0;
            gr_fl_render_rows(&fl, y, y + 1, &img);
#if GR_OPENMP
#pragma omp atomic capture
#endif
            done = ++rows_done;
            /* Any thread may report (one that finishes no row must not
             * silence the line); the update itself is rate-limited. */
#if GR_OPENMP
#pragma omp critical(grotto_progress)
#endif
            cli_progress_update(&prog, (double)done / (double)img.height);
        }
        cli_progress_end(&prog);
        st = gr_image_write(out, &img, (float)scene.image.exposure, &err);
        if (st != GR_OK) {
            /* The input was fine; failing to write the output is a
             * runtime failure. */
            fprintf(stderr, "grotto: %s\n", err.msg);
            code = EXIT_RUNTIME;
        }
    } else {
        code = cli_fail(st, err.msg);
    }
    free(img.rgb);
    free(normals);
    free(skyvis);
    cli_free_world(&w);
    (void)n_threads;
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
    buf = (char *)malloc(n + 1);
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
