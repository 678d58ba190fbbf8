/*
 * transport_cmd.c - setting up the paper's transmission for a render: the
 * precompute of the floor and volume fields (in parallel over points), or
 * their reuse from a cache file (--cache FILE), keyed by a hash of every
 * input that changes them (gr_transport_key) and checked in full by
 * gr_cache_read; anything but a perfect match is recomputed and the file
 * rewritten (atomically), never trusted. A file that is not a grotto cache
 * (FOREIGN) or cannot be read is not overwritten.
 */
#include "cli.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if GR_OPENMP
#include <omp.h>
#endif

#define TAG_FLOOR GR_CACHE_TAG('F', 'L', 'O', 'R')
#define TAG_VOLUME GR_CACHE_TAG('V', 'O', 'L', 'U')

static void sections(cli_transport *ct, gr_cache_section sec[2])
{
    const gr_transport *tr = &ct->tr;
    sec[0].tag = TAG_FLOOR;
    sec[0].count = (uint64_t)tr->fnx * (uint64_t)tr->fnz * 3u * (uint64_t)tr->nc;
    sec[0].data = tr->floor_e;
    sec[1].tag = TAG_VOLUME;
    sec[1].count = (uint64_t)tr->vnx * (uint64_t)tr->vnz * (uint64_t)tr->vny * 3u * (uint64_t)tr->nc;
    sec[1].data = tr->vol_e;
}

/* Runs fn over items [0, n) on n_threads (chunks of chunk items; every
 * item is independent, so the split never changes the result), with a
 * progress line labelled label; returns the seconds it took. */
static double run_items(const char *label, int n, int chunk, int quiet, int n_threads,
                        void (*fn)(void *ctx, uint32_t i), void *ctx)
{
    cli_progress prog;
    double t0 = cli_now();
    int i = 0;
    (void)n_threads;
    (void)chunk;
    cli_progress_begin(&prog, label, quiet);
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, chunk) num_threads(n_threads)
#endif
    for (i = 0; i < n; i++) {
        fn(ctx, (uint32_t)i);
        if ((i & 15) == 0) {
#if GR_OPENMP
#pragma omp critical(grotto_progress)
#endif
            cli_progress_update(&prog, (double)i / (double)n);
        }
    }
    cli_progress_end(&prog);
    return cli_now() - t0;
}

static void precompute_item(void *ctx, uint32_t i)
{
    cli_transport *ct = (cli_transport *)ctx;
    gr_transport_precompute(&ct->tr, i, i + 1u);
}

static void sun_map_item(void *ctx, uint32_t i)
{
    cli_transport *ct = (cli_transport *)ctx;
    gr_transport_sun_map(&ct->tr, i, i + 1u);
}

typedef struct ms_ctx {
    cli_transport *ct;
    const gr_sky *sky;
} ms_ctx;

static void ms_item(void *ctx, uint32_t i)
{
    ms_ctx *m = (ms_ctx *)ctx;
    gr_transport_ms(&m->ct->tr, m->sky, i, i + 1u);
}

gr_status cli_transport_setup(cli_transport *ct, const gr_scene *s, cli_world *w,
                              const char *cache, int n_threads, int quiet, gr_error *err)
{
    size_t bytes = 0;
    gr_status st = GR_OK;
    gr_cache_section sec[2];
    uint64_t key = 0;

    memset(ct, 0, sizeof *ct);
    st = gr_transport_size(s, &bytes, err);
    if (st != GR_OK) {
        return st;
    }
    ct->mem = cli_alloc16(bytes);
    if (ct->mem == NULL) {
        return gr_error_set(err, GR_ENOMEM, "out of memory for the precomputed fields (%zu bytes)",
                            bytes);
    }
    st = gr_transport_init(&ct->tr, s, &w->mesh, w->bvh, ct->mem, bytes, err);
    if (st != GR_OK) {
        return st;
    }
    {
        gr_error note;
        if (gr_transport_advise(s, &w->mesh, &note)) {
            fprintf(stderr, "grotto: notice: %s\n", note.msg);
        }
    }
    if (s->render.method == GR_METHOD_REFERENCE) {
        /* The reference integrates by rays alone: the fields, the sun's
         * grid and the sky's SH would be computed for nothing (and the
         * cache neither read nor written). */
        return GR_OK;
    }
    sections(ct, sec);
    key = gr_transport_key(&ct->tr);
    if (cache != NULL) {
        gr_cache_result why = GR_CACHE_OK;
        gr_error e;
        if (gr_cache_read(cache, key, sec, 2, &why, &e) == GR_OK) {
            ct->loaded = 1;
        } else if (why == GR_CACHE_FOREIGN || why == GR_CACHE_ERROR) {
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
    if (!ct->loaded) {
        ct->precompute_s = run_items("precompute", (int)gr_transport_points(&ct->tr), 4, quiet,
                                     n_threads, precompute_item, ct);
        if (cache != NULL) {
            gr_error e;
            if (gr_cache_write(cache, key, sec, 2, &e) != GR_OK) {
                fprintf(stderr, "grotto: %s (the render goes on without a cache)\n", e.msg);
            }
        }
    }
    if (ct->tr.sun_v != NULL) {
        int n = ct->tr.vnx * ct->tr.vnz * ct->tr.vny, i = 0;
#if GR_OPENMP
#pragma omp parallel for schedule(dynamic, 64) num_threads(n_threads)
#endif
        for (i = 0; i < n; i++) {
            gr_transport_sun_grid(&ct->tr, (uint32_t)i, (uint32_t)i + 1u);
        }
    }
    if (ct->tr.sun_map != NULL) {
        ct->sunmap_s = run_items("sun map", GR_TR_SUN_MAP, 8, quiet, n_threads, sun_map_item, ct);
        ct->tr.sun_map_ready = 1;
    }
    (void)n_threads;
    gr_transport_set_sky(&ct->tr, &w->sky);
    if (gr_transport_ms_points(&ct->tr) > 0) {
        /* The multiply scattered light at the grid's nodes: per sky and
         * sun, so never cached. */
        ms_ctx mc;
        mc.ct = ct;
        mc.sky = &w->sky;
        ct->ms_s = run_items("multiple scattering", (int)gr_transport_ms_points(&ct->tr), 1, quiet,
                             n_threads, ms_item, &mc);
        gr_transport_ms_finish(&ct->tr);
    }
    return GR_OK;
}

void cli_transport_free(cli_transport *ct)
{
    free(ct->mem);
    ct->mem = NULL;
}
