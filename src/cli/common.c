/*
 * common.c - what the commands share: loading a scene with its overrides,
 * loading what it points at (cave mesh, environment map), and the
 * progress line.
 */
#define _POSIX_C_SOURCE 200809L
#include "cli.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#if GR_OPENMP
#include <omp.h>
#endif

gr_status cli_load_scene(const cli_scene_opts *o, gr_scene *s, gr_error *err)
{
    gr_status st = GR_OK;
    int i = 0;

    if (o->path != NULL) {
        st = gr_scene_load(o->path, s, err);
    } else {
        gr_scene_default(s);
    }
    for (i = 0; st == GR_OK && i < o->n_sets; i++) {
        st = gr_scene_set(s, o->sets[i], err);
    }
    if (st == GR_OK) {
        st = gr_scene_validate(s, err);
        /* The checks across keys have no line; name the file at least. */
        if (st != GR_OK && o->path != NULL && err != NULL) {
            char tmp[GR_PATH_MAX + sizeof err->msg + 4];
            size_t n = 0;
            snprintf(tmp, sizeof tmp, "%.*s: %s", GR_PATH_MAX, o->path, err->msg);
            n = strlen(tmp);
            if (n >= sizeof err->msg) {
                n = sizeof err->msg - 1;
            }
            memcpy(err->msg, tmp, n);
            err->msg[n] = '\0';
        }
    }
    return st;
}

/* Prefixes err->msg with "SCENE:LINE: key: " when the scene came from a
 * file, so a missing or malformed referenced file names where it was set. */
static void blame_key(const gr_scene *s, int line, const char *key, gr_error *err)
{
    char tmp[GR_PATH_MAX + sizeof err->msg + 64];
    size_t n = 0;
    if (err == NULL) {
        return;
    }
    if (s->source[0] != '\0' && line > 0) {
        snprintf(tmp, sizeof tmp, "%s:%d: %s: %s", s->source, line, key, err->msg);
    } else {
        snprintf(tmp, sizeof tmp, "%s: %s", key, err->msg);
    }
    n = strlen(tmp);
    if (n >= sizeof err->msg) {
        n = sizeof err->msg - 1;
    }
    memcpy(err->msg, tmp, n);
    err->msg[n] = '\0';
}

gr_status cli_load_files(const gr_scene *s, cli_world *w, gr_error *err)
{
    gr_status st = GR_OK;
    char path[GR_PATH_MAX];

    memset(w, 0, sizeof *w);
    if (!s->cave.builtin && !s->cave.none) {
        st = gr_scene_resolve_path(s, s->cave.obj, path, sizeof path, err);
        if (st == GR_OK) {
            st = gr_obj_load(path, cli_allocator(), &w->obj, err);
            if (st == GR_EIO) {
                blame_key(s, s->cave.obj_line, "cave.mesh", err);
            }
        }
        if (st == GR_OK) {
            w->mesh = gr_mesh_data_view(&w->obj);
            st = gr_mesh_validate(&w->mesh, err);
        }
        if (st != GR_OK) {
            cli_free_world(w);
            return st;
        }
    }
    if (s->sky.kind == GR_SKY_ENVMAP) {
        st = gr_scene_resolve_path(s, s->sky.envmap, path, sizeof path, err);
        if (st == GR_OK) {
            st = gr_envmap_load(path, cli_allocator(), &w->envmap, err);
            if (st == GR_EIO) {
                blame_key(s, s->sky.envmap_line, "sky.envmap", err);
            }
        }
        if (st != GR_OK) {
            cli_free_world(w);
            return st;
        }
    }
    return GR_OK;
}

gr_status cli_load_world(const gr_scene *s, cli_world *w, gr_error *err)
{
    gr_status st = cli_load_files(s, w, err);
    if (st != GR_OK) {
        return st;
    }
    if (s->cave.builtin) {
        uint32_t nv = 0, nt = 0;
        gr_cave_builtin_counts(&nv, &nt);
        w->builtin_verts = (gr_vec3 *)cli_malloc(sizeof(gr_vec3) * nv);
        w->builtin_idx = (uint32_t *)cli_malloc(sizeof(uint32_t) * 3u * nt);
        if (w->builtin_verts == NULL || w->builtin_idx == NULL) {
            cli_free_world(w);
            return gr_error_set(err, GR_ENOMEM, "out of memory building the built-in cave");
        }
        gr_cave_builtin_build(w->builtin_verts, w->builtin_idx, &w->mesh);
    }
    st = gr_sky_init(&w->sky, &s->sky, &s->sun, (s->sky.kind == GR_SKY_ENVMAP) ? &w->envmap : NULL,
                     err);
    if (st == GR_OK && w->mesh.n_tris > 0) {
        gr_bvh *b = NULL;
        st = cli_build_bvh(&w->mesh, &w->bvh_mem, &b, err);
        w->bvh = b;
    }
    if (st != GR_OK) {
        cli_free_world(w);
    }
    return st;
}

/* ---- the renderer's hooks ----------------------------------------------------- */

static void threads_run(void *user, uint32_t n, gr_task_fn body, void *ctx)
{
    long i = 0;
    int nt = *(int *)user;
    (void)nt;
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt)
#endif
    for (i = 0; i < (long)n; i++) {
#if GR_OPENMP
        body(ctx, (uint32_t)i, omp_get_thread_num());
#else
        body(ctx, (uint32_t)i, 0);
#endif
    }
}

gr_threads cli_threads(int *n)
{
    gr_threads t;
    t.n = *n;
    t.run = threads_run;
    t.user = n;
    return t;
}

void cli_progress_hook(void *user, const char *what, double f)
{
    cli_progress_hooked *h = (cli_progress_hooked *)user;
    if (f <= 0.0) {
        cli_progress_begin(&h->p, what, h->quiet);
        h->best = 0.0;
    } else if (f >= 1.0) {
        cli_progress_end(&h->p);
    } else {
#if GR_OPENMP
#pragma omp critical(grotto_progress)
#endif
        if (f > h->best) {
            h->best = f;
            cli_progress_update(&h->p, f);
        }
    }
}

int cli_parse_int(const char *s, long lo, long hi, int *out)
{
    char *end = NULL;
    long v = 0;
    if (s == NULL || *s == '\0') {
        return 0;
    }
    v = strtol(s, &end, 10);
    if (*end != '\0' || v < lo || v > hi) {
        return 0;
    }
    *out = (int)v;
    return 1;
}

/* The allocation-failure hook for tests (docs/robustness.md): with
 * GROTTO_FAIL_ALLOC=N in the environment, the program's Nth allocation
 * (counting every cli_malloc, cli_calloc, cli_alloc16 and allocation by
 * an io/ reader through cli_allocator) fails as if memory had run out.
 * Allocations happen on the main thread only. */
static long alloc_calls = 0, alloc_fail_at = -1;

static int alloc_fails(void)
{
    if (alloc_fail_at < 0) {
        const char *e = getenv("GROTTO_FAIL_ALLOC");
        alloc_fail_at = (e != NULL) ? strtol(e, NULL, 10) : 0;
    }
    alloc_calls++;
    return alloc_fail_at > 0 && alloc_calls == alloc_fail_at;
}

void *cli_malloc(size_t n)
{
    return alloc_fails() ? NULL : malloc((n > 0) ? n : 1);
}

void *cli_calloc(size_t n, size_t size)
{
    return alloc_fails() ? NULL : calloc((n > 0) ? n : 1, (size > 0) ? size : 1);
}

void *cli_alloc16(size_t n)
{
    void *p = NULL;
    if (alloc_fails()) {
        return NULL;
    }
    /* malloc guarantees only alignof(max_align_t), which is 8 on 32-bit
     * ARM; the BVH wants 16. */
    if (posix_memalign(&p, 16, (n > 0) ? n : 1) != 0) {
        return NULL;
    }
    return p;
}

static void *cli_realloc_fn(void *ud, void *p, size_t old_size, size_t new_size)
{
    (void)ud;
    (void)old_size;
    if (new_size == 0) {
        free(p);
        return NULL;
    }
    return alloc_fails() ? NULL : realloc(p, new_size);
}

const gr_allocator *cli_allocator(void)
{
    static const gr_allocator a = {cli_realloc_fn, NULL};
    return &a;
}

int cli_mul(size_t a, size_t b, size_t *out)
{
    if (a != 0 && b > (size_t)-1 / a) {
        return 0;
    }
    *out = a * b;
    return 1;
}

gr_status cli_build_bvh(const gr_mesh *mesh, void **tree, gr_bvh **bvh, gr_error *err)
{
    size_t tb = 0, sb = 0;
    void *scratch = NULL;
    gr_status st = gr_bvh_build_size(mesh->n_tris, NULL, &tb, &sb, err);
    *tree = NULL;
    *bvh = NULL;
    if (st != GR_OK) {
        return st;
    }
    *tree = cli_alloc16(tb);
    scratch = cli_alloc16(sb);
    if (*tree == NULL || scratch == NULL) {
        free(*tree);
        free(scratch);
        *tree = NULL;
        return gr_error_set(err, GR_ENOMEM, "out of memory for the BVH (%zu bytes)", tb + sb);
    }
    st = gr_bvh_build(mesh, NULL, *tree, tb, scratch, sb, bvh, err);
    free(scratch);
    if (st != GR_OK) {
        free(*tree);
        *tree = NULL;
    }
    return st;
}

void cli_free_world(cli_world *w)
{
    free(w->bvh_mem);
    w->bvh_mem = NULL;
    w->bvh = NULL;
    free(w->builtin_verts);
    free(w->builtin_idx);
    w->builtin_verts = NULL;
    w->builtin_idx = NULL;
    if (w->obj.verts != NULL || w->obj.idx != NULL) {
        gr_mesh_data_free(&w->obj);
    }
    if (w->envmap.rgb != NULL) {
        gr_envmap_free(&w->envmap, cli_allocator());
    }
}

double cli_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ((double)ts.tv_nsec * 1e-9);
}

void cli_progress_begin(cli_progress *p, const char *what, int quiet)
{
    p->enabled = !quiet && isatty(STDERR_FILENO);
    p->what = what;
    p->start = cli_now();
    p->last = 0.0;
}

void cli_progress_update(cli_progress *p, double fraction)
{
    double now = 0.0, elapsed = 0.0;
    if (!p->enabled) {
        return;
    }
    now = cli_now();
    if (now - p->last < 0.1 && fraction < 1.0) {
        return;
    }
    p->last = now;
    elapsed = now - p->start;
    if (fraction > 0.0) {
        double left = (elapsed / fraction) - elapsed;
        fprintf(stderr, "\rgrotto: %s %3d%%  %.1f s elapsed, %.1f s left   ", p->what,
                (int)(fraction * 100.0), elapsed, left);
    } else {
        fprintf(stderr, "\rgrotto: %s   0%%", p->what);
    }
    fflush(stderr);
}

void cli_progress_end(cli_progress *p)
{
    if (p->enabled) {
        /* Clear the line so the next output starts clean. */
        fprintf(stderr, "\r%70s\r", "");
        fflush(stderr);
    }
}
