/*
 * renderer.c - the whole pipeline in caller memory (grotto/render.h).
 *
 * The block is carved in a fixed order (every part 16-aligned): the
 * built-in cave, the per-vertex normals and sky light, the BVH's tree, the
 * transport's fields and tables, the waves, the surface grid and the
 * transformed vertices, the raster bins, then per thread a G-buffer band and
 * a band image. The BVH's build scratch is needed during init only, before
 * any frame buffer is touched, so it shares their bytes: the tail of the
 * block is max(scratch, frame buffers).
 *
 * A frame (as the CLI's has always been): the waves at time t; with the
 * rasterizer, the grid of waves.grid^2 vertices over the water the camera
 * sees and the cave are transformed and binned once, then each band of
 * band_rows sample rows is drawn into its thread's G-buffer and shaded
 * (pixels seeing neither fall back to the camera ray); ray casting renders
 * BAND_ROWS pixel rows a band. Bands are independent and each thread has
 * its own G-buffer, so the bits do not depend on the thread count.
 * Pixels are areas (render.samples = S): the rasterizer draws the sample
 * grid, S times as wide and tall, in bands of whole pixel rows, each band
 * reduced to its pixels (docs/raster.md, Supersampling).
 */
#include "grotto/render.h"

#include <string.h>

#define BAND_ROWS 16
#define GRID_REACH GR_R(400.0) /* m: how far the surface grid reaches */
#define GRID_PAD GR_R(4.0)     /* m: margin for wave displacement */
/* Rows of cells of the water grid a thread holds at once (its vertices,
 * normals and transforms; 405 KB at the paper's 256 vertices a side): a
 * band draws the strips of rows that reach it, so the whole grid never
 * exists. More rows a strip: fewer strips a band and fewer rows built
 * twice; fewer: less memory. */
#define STRIP_ROWS 32
#define ALIGN 16u

#define TAG_FLOOR GR_CACHE_TAG('F', 'L', 'O', 'R')
#define TAG_VOLUME GR_CACHE_TAG('V', 'O', 'L', 'U')

/* ---- the block's layout ------------------------------------------------------ */

/* A running size: each part rounded up to ALIGN; ok drops to 0 on overflow. */
typedef struct layout {
    size_t n;
    int ok;
} layout;

static size_t take(layout *l, size_t bytes)
{
    size_t at = l->n, r = (bytes + (ALIGN - 1u)) & ~(size_t)(ALIGN - 1u);
    if (r < bytes || l->n + r < l->n) {
        l->ok = 0;
        return 0;
    }
    l->n += r;
    return at;
}

/* count * size, or 0 with *ok = 0 on overflow. */
static size_t mul(size_t count, size_t size, int *ok)
{
    if (size != 0 && count > (size_t)-1 / size) {
        *ok = 0;
        return 0;
    }
    return count * size;
}

/* Sample rows of a raster band at S samples a side: as many whole pixel
 * rows as BAND_ROWS sample rows hold (16 for S = 1, 2, 4, 8, 16; 15 for 3
 * and 5), and one pixel row (S sample rows) for S > BAND_ROWS / 2. */
static int band_rows_of(int s)
{
    return s * ((BAND_ROWS / s > 1) ? (BAND_ROWS / s) : 1);
}

/* Every part's offset in the block, and its size. */
typedef struct plan {
    uint32_t nv, nt;          /* the cave's counts */
    int builtin;
    size_t o_verts, o_idx, o_normals, o_skyvis, o_water;
    size_t o_tree, tree_bytes, scratch_bytes;
    size_t o_tr, tr_bytes;
    size_t o_waves, waves_bytes;
    size_t grid_nv, grid_nt;
    int strip_rows;           /* rows of cells a strip holds */
    size_t strip_nv;          /* its vertices */
    size_t o_xf_cave;
    size_t o_bins, bin_bytes;
    size_t o_timers, o_fail;
    size_t o_gbs, o_bands;    /* the arrays of structs */
    size_t o_frame;           /* from here: per thread buffers, or the BVH scratch */
    size_t gb_bytes, band_bytes;
    size_t o_gb_mem, o_band_mem, o_keep, keep_bytes; /* keep: render.transmission_tol's rows */
    size_t o_sidx, o_rowband, o_spos, o_snrm, o_sxf; /* the grid's strips (frame) */
    int n_threads, sub_w, sub_h, band_rows, raster, transport;
    size_t total;
} plan;

static gr_status make_plan(const gr_renderer_desc *d, plan *p, gr_error *err)
{
    const gr_scene *s = d->scene;
    layout l;
    int ok = 1, i = 0;
    gr_status st = GR_OK;
    size_t frame = 0;

    memset(p, 0, sizeof *p);
    if (s == NULL) {
        return gr_error_set(err, GR_EINVAL, "renderer: no scene given");
    }
    st = gr_scene_validate(s, err);
    if (st != GR_OK) {
        return st;
    }
    if (s->cave.builtin) {
        if (d->mesh != NULL) {
            return gr_error_set(err, GR_EINVAL,
                                "renderer: the scene's cave is the built-in one, but a mesh was given");
        }
        gr_cave_builtin_counts(&p->nv, &p->nt);
        p->builtin = 1;
    } else if (!s->cave.none) {
        if (d->mesh == NULL) {
            return gr_error_set(err, GR_EINVAL,
                                "renderer: the scene's cave is %s: load it (gr_obj_load) and give it "
                                "as desc.mesh",
                                s->cave.obj);
        }
        p->nv = d->mesh->n_verts;
        p->nt = d->mesh->n_tris;
    }
    if (s->sky.kind == GR_SKY_ENVMAP && d->envmap == NULL) {
        return gr_error_set(err, GR_EINVAL,
                            "renderer: the scene's sky is the map %s: load it (gr_envmap_load) and "
                            "give it as desc.envmap",
                            s->sky.envmap);
    }
    if ((unsigned)d->primary > (unsigned)GR_PRIMARY_RAYCAST ||
        (unsigned)d->aov >= (unsigned)GR_AOV_COUNT) {
        return gr_error_set(err, GR_EINVAL, "renderer: desc.primary or desc.aov out of range");
    }
    p->n_threads = (d->threads.n > 0) ? d->threads.n : 1;
    if (p->n_threads > 4096) {
        return gr_error_set(err, GR_ERANGE, "renderer: %d threads (limit 4096)", p->n_threads);
    }
    p->raster = (d->primary == GR_PRIMARY_RASTER);
    p->transport = (s->render.method != GR_METHOD_FIRST_LIGHT);
    l.n = 0;
    l.ok = 1;
    if (p->builtin) {
        p->o_verts = take(&l, mul(p->nv, sizeof(gr_vec3), &ok));
        p->o_idx = take(&l, mul(p->nt, 3u * sizeof(uint32_t), &ok));
    }
    /* one more than the vertices: never a zero-sized part */
    p->o_normals = take(&l, mul((size_t)p->nv + 1u, sizeof(gr_vec3), &ok));
    p->o_skyvis = take(&l, mul((size_t)p->nv + 1u, 6u * sizeof(gr_real), &ok));
    if (p->transport) {
        /* the water's light on the rock above it */
        p->o_water = take(&l, mul((size_t)p->nv + 1u, 6u * sizeof(gr_real), &ok));
    }
    if (p->nt > 0) {
        st = gr_bvh_build_size(p->nt, NULL, &p->tree_bytes, &p->scratch_bytes, err);
        if (st != GR_OK) {
            return st;
        }
        p->o_tree = take(&l, p->tree_bytes);
    }
    if (p->transport) {
        st = gr_transport_size(s, &p->tr_bytes, err);
        if (st != GR_OK) {
            return st;
        }
        p->o_tr = take(&l, p->tr_bytes);
    }
    p->waves_bytes = gr_waves_size_bytes(&s->waves);
    if (p->waves_bytes == 0) {
        return gr_error_set(err, GR_EINVAL, "renderer: cannot set up the waves of the scene");
    }
    p->o_waves = take(&l, p->waves_bytes);
    p->o_timers = take(&l, mul((size_t)p->n_threads, 2u * sizeof(double), &ok));
    p->o_fail = take(&l, mul((size_t)p->n_threads, sizeof(gr_error) + sizeof(int), &ok));
    p->o_gbs = take(&l, mul((size_t)p->n_threads, sizeof(gr_gbuffer), &ok));
    p->o_bands = take(&l, mul((size_t)p->n_threads, sizeof(gr_image), &ok));
    p->sub_w = s->render.samples * s->image.width;
    p->sub_h = s->render.samples * s->image.height;
    p->band_rows = band_rows_of(s->render.samples);
    if (p->raster) {
        if (p->sub_w > GR_RASTER_MAX_SIZE || p->sub_h > GR_RASTER_MAX_SIZE) {
            return gr_error_set(err, GR_ERANGE,
                                "render.samples = %d: the rasterizer's sample grid, %d x %d, is over "
                                "%d a side; use fewer samples or --primary raycast",
                                s->render.samples, p->sub_w, p->sub_h, GR_RASTER_MAX_SIZE);
        }
        gr_water_grid_counts(s->waves.grid, &p->grid_nv, &p->grid_nt);
        p->strip_rows = (s->waves.grid - 1 < STRIP_ROWS) ? (s->waves.grid - 1) : STRIP_ROWS;
        p->strip_nv = mul((size_t)p->strip_rows + 1u, (size_t)s->waves.grid, &ok);
        p->o_xf_cave = take(&l, mul((size_t)p->nv + 1u, sizeof(gr_raster_vertex), &ok));
        /* The cave's triangles only (the grid is drawn by strips): the
         * bound depends on their count (two entries a triangle at most),
         * which does not change between frames. */
        if (p->nt > 0) {
            p->bin_bytes = gr_raster_bin_size(p->sub_h, p->band_rows, 1, (uint64_t)p->nt);
            if (p->bin_bytes == 0) {
                return gr_error_set(err, GR_ERANGE,
                                    "renderer: the raster bins do not fit in memory");
            }
            p->o_bins = take(&l, p->bin_bytes);
        }
        p->gb_bytes = gr_gbuffer_size(p->sub_w, p->band_rows);
        if (p->gb_bytes == 0) {
            return gr_error_set(err, GR_ERANGE, "renderer: the G-buffer does not fit in memory");
        }
    }
    /* A band image: the pixel rows of one band. */
    p->band_bytes = mul(mul((size_t)s->image.width, 3u * sizeof(float), &ok),
                        (size_t)(p->raster ? (p->band_rows / s->render.samples) : BAND_ROWS), &ok);
    /* whole multiples of ALIGN, so that part i starts at i * bytes */
    p->gb_bytes = (p->gb_bytes + (ALIGN - 1u)) & ~(size_t)(ALIGN - 1u);
    p->band_bytes = (p->band_bytes + (ALIGN - 1u)) & ~(size_t)(ALIGN - 1u);
    p->o_frame = l.n;
    p->o_gb_mem = p->o_frame;
    for (i = 0; i < p->n_threads && p->raster; i++) {
        (void)take(&l, p->gb_bytes);
    }
    p->o_band_mem = l.n;
    for (i = 0; i < p->n_threads; i++) {
        (void)take(&l, p->band_bytes);
    }
    /* per thread three rows of transmitted parts, where pixels may take
     * their neighbours' mean (at S = 1) */
    p->keep_bytes = 0;
    if (s->render.samples == 1 && s->render.transmission_tol > 0.0f) {
        p->keep_bytes = (gr_shader_blocks_size(s->image.width) + (ALIGN - 1u)) & ~(size_t)(ALIGN - 1u);
    }
    p->o_keep = l.n;
    for (i = 0; i < p->n_threads && p->keep_bytes > 0; i++) {
        (void)take(&l, p->keep_bytes);
    }
    if (p->raster) {
        /* a strip's triangles (the same for every strip), each row of
         * cells' first and last band, and per thread a strip's vertices */
        p->o_sidx = take(&l, mul(mul((size_t)p->strip_rows, (size_t)s->waves.grid - 1u, &ok),
                                 6u * sizeof(uint32_t), &ok));
        p->o_rowband = take(&l, mul((size_t)s->waves.grid, 2u * sizeof(int32_t), &ok));
        p->o_spos = take(&l, mul(mul(p->strip_nv, (size_t)p->n_threads, &ok), sizeof(gr_vec3), &ok));
        p->o_snrm = take(&l, mul(mul(p->strip_nv, (size_t)p->n_threads, &ok), sizeof(gr_vec3), &ok));
        p->o_sxf = take(&l, mul(mul(p->strip_nv, (size_t)p->n_threads, &ok),
                                sizeof(gr_raster_vertex), &ok));
    }
    frame = l.n - p->o_frame;
    if (p->scratch_bytes > frame) {
        (void)take(&l, p->scratch_bytes - frame);
    }
    if (!ok || !l.ok) {
        return gr_error_set(err, GR_ERANGE,
                            "renderer: the scene needs more memory than this machine can address");
    }
    /* and up to ALIGN - 1 bytes to align the caller's block */
    p->total = l.n + (ALIGN - 1u);
    if (p->total < l.n) {
        return gr_error_set(err, GR_ERANGE,
                            "renderer: the scene needs more memory than this machine can address");
    }
    return GR_OK;
}

gr_status gr_renderer_size(const gr_renderer_desc *desc, size_t *bytes, gr_error *err)
{
    plan p;
    gr_status st = GR_OK;
    if (desc == NULL || bytes == NULL) {
        return gr_error_set(err, GR_EINVAL, "renderer: no description or no size given");
    }
    st = make_plan(desc, &p, err);
    *bytes = (st == GR_OK) ? p.total : 0;
    return st;
}

/* ---- running items --------------------------------------------------------------- */

static void run(gr_renderer *r, uint32_t n, gr_task_fn body, void *ctx)
{
    uint32_t i = 0;
    if (r->d.threads.run != NULL && r->n_threads > 1) {
        r->d.threads.run(r->d.threads.user, n, body, ctx);
        return;
    }
    for (i = 0; i < n; i++) {
        body(ctx, i, 0);
    }
}

static double now(const gr_renderer *r)
{
    return (r->d.clock != NULL) ? r->d.clock() : 0.0;
}

static void progress(const gr_renderer *r, const char *what, double f)
{
    if (r->d.progress != NULL) {
        r->d.progress(r->d.progress_user, what, f);
    }
}

/* A step's items with its progress: every 16th item reports. */
typedef struct step {
    gr_renderer *r;
    const char *what;
    uint32_t n;
    void (*fn)(gr_renderer *r, uint32_t i);
} step;

static void step_item(void *ctx, uint32_t i, int thread)
{
    step *s = (step *)ctx;
    (void)thread;
    s->fn(s->r, i);
    if ((i & 15u) == 0u) {
        /* strictly between 0 (begin) and 1 (end) */
        progress(s->r, s->what, (double)(i + 1u) / (double)(s->n + 1u));
    }
}

static double run_step(gr_renderer *r, const char *what, uint32_t n,
                       void (*fn)(gr_renderer *r, uint32_t i))
{
    step s;
    double t0 = now(r);
    s.r = r;
    s.what = what;
    s.n = n;
    s.fn = fn;
    progress(r, what, 0.0);
    run(r, n, step_item, &s);
    progress(r, what, 1.0);
    return now(r) - t0;
}

/* ---- set-up ------------------------------------------------------------------------- */

gr_status gr_renderer_init(gr_renderer *r, const gr_renderer_desc *desc, void *mem, size_t size,
                           gr_error *err)
{
    plan p;
    unsigned char *m = (unsigned char *)mem;
    const gr_scene *s = NULL;
    gr_status st = GR_OK;
    int i = 0;
    double t0 = 0;

    if (r == NULL || desc == NULL) {
        return gr_error_set(err, GR_EINVAL, "renderer: no renderer or no description given");
    }
    memset(r, 0, sizeof *r);
    st = make_plan(desc, &p, err);
    if (st != GR_OK) {
        return st;
    }
    if (mem == NULL) {
        return gr_error_set(err, GR_EINVAL, "renderer: no memory given");
    }
    if (size < p.total) {
        return gr_error_set(err, GR_ERANGE, "renderer: %zu bytes given, the scene needs %zu", size,
                            p.total);
    }
    /* The parts are 16-aligned from here (the BVH needs it). */
    m += (ALIGN - ((uintptr_t)m & (ALIGN - 1u))) & (ALIGN - 1u);
    r->d = *desc;
    r->scene = s = desc->scene;
    r->n_threads = p.n_threads;
    r->stats.bytes = p.total;
    t0 = now(r);
    if (p.builtin) {
        gr_cave_builtin_build((gr_vec3 *)(void *)(m + p.o_verts), (uint32_t *)(void *)(m + p.o_idx),
                              &r->mesh);
    } else if (desc->mesh != NULL) {
        r->mesh = *desc->mesh;
        st = gr_mesh_validate(&r->mesh, err);
        if (st != GR_OK) {
            return st;
        }
    }
    if (r->mesh.n_tris > 0) {
        gr_bvh *b = NULL;
        st = gr_bvh_build(&r->mesh, NULL, m + p.o_tree, p.tree_bytes, m + p.o_frame,
                          p.scratch_bytes, &b, err);
        if (st != GR_OK) {
            return st;
        }
        r->bvh = b;
    }
    r->stats.bvh_s = now(r) - t0;
    st = gr_sky_init(&r->sky, &s->sky, &s->sun,
                     (s->sky.kind == GR_SKY_ENVMAP) ? desc->envmap : NULL, err);
    if (st == GR_OK) {
        st = gr_shader_init(&r->fl, s, &r->mesh, r->bvh, &r->sky, s->image.width, s->image.height,
                        (gr_vec3 *)(void *)(m + p.o_normals), (gr_real *)(void *)(m + p.o_skyvis),
                        err);
    }
    if (st != GR_OK) {
        return st;
    }
    r->fl.aov = desc->aov;
    if (p.transport) {
        st = gr_transport_init(&r->tr, s, &r->mesh, r->bvh, m + p.o_tr, p.tr_bytes, err);
        if (st != GR_OK) {
            return st;
        }
        r->has_transport = 1;
        gr_shader_set_water_light(&r->fl, (gr_real *)(void *)(m + p.o_water));
        /* The reference integrates by rays alone: no fields to compute. */
        r->fields_ready = (s->render.method == GR_METHOD_REFERENCE);
    } else {
        r->fields_ready = 1;
    }
    st = gr_waves_init(&s->waves, s->render.seed, m + p.o_waves, p.waves_bytes, &r->waves, err);
    if (st != GR_OK) {
        return st;
    }
    {
        double *t = (double *)(void *)(m + p.o_timers);
        r->raster_s = t;
        r->shade_s = t + p.n_threads;
    }
    r->fail = (gr_error *)(void *)(m + p.o_fail);
    r->fail_band = (int *)(void *)(m + p.o_fail + ((size_t)p.n_threads * sizeof(gr_error)));
    r->gbs = (gr_gbuffer *)(void *)(m + p.o_gbs);
    r->bands = (gr_image *)(void *)(m + p.o_bands);
    r->sub_w = p.sub_w;
    r->sub_h = p.sub_h;
    r->band_rows = p.raster ? p.band_rows : BAND_ROWS;
    r->keep = (p.keep_bytes > 0) ? (unsigned char *)(m + p.o_keep) : NULL;
    r->keep_bytes = p.keep_bytes;
    for (i = 0; i < p.n_threads; i++) {
        r->bands[i].width = s->image.width;
        r->bands[i].height = p.raster ? (p.band_rows / s->render.samples) : BAND_ROWS;
        r->bands[i].rgb = (float *)(void *)(m + p.o_band_mem + ((size_t)i * p.band_bytes));
    }
    if (p.raster) {
        r->grid_n = s->waves.grid;
        r->strip_rows = p.strip_rows;
        r->strip_nv = p.strip_nv;
        r->strip_idx = (uint32_t *)(void *)(m + p.o_sidx);
        r->row_band = (int32_t *)(void *)(m + p.o_rowband);
        r->spos = (gr_vec3 *)(void *)(m + p.o_spos);
        r->snrm = (gr_vec3 *)(void *)(m + p.o_snrm);
        r->sxf = (gr_raster_vertex *)(void *)(m + p.o_sxf);
        r->xf_cave = (gr_raster_vertex *)(void *)(m + p.o_xf_cave);
        r->bin_mem = (p.bin_bytes > 0) ? (m + p.o_bins) : NULL;
        r->bin_size = p.bin_bytes;
        /* A strip's triangles depend on the grid's size only: once (after
         * the BVH, whose scratch these bytes were); each strip is new
         * vertices under them. */
        st = gr_water_grid_strip_indices(r->grid_n, r->strip_rows, r->strip_idx, err);
        for (i = 0; i < p.n_threads && st == GR_OK; i++) {
            /* after the BVH: the G-buffers reuse its scratch */
            st = gr_gbuffer_init(&r->gbs[i], p.sub_w, p.band_rows,
                                 m + p.o_gb_mem + ((size_t)i * p.gb_bytes), p.gb_bytes, err);
        }
    }
    return st;
}

/* ---- the fields ------------------------------------------------------------------------ */

int gr_renderer_sections(gr_renderer *r, gr_cache_section sec[GR_RENDER_SECTIONS], uint64_t *key)
{
    const gr_transport *tr = &r->tr;
    if (!r->has_transport || r->scene->render.method != GR_METHOD_FAST) {
        return 0;
    }
    sec[0].tag = TAG_FLOOR;
    sec[0].count = (uint64_t)tr->fnx * (uint64_t)tr->fnz * 3u * (uint64_t)tr->nc;
    sec[0].data = tr->floor_e;
    sec[1].tag = TAG_VOLUME;
    sec[1].count = (uint64_t)tr->vnx * (uint64_t)tr->vnz * (uint64_t)tr->vny * 3u * (uint64_t)tr->nc;
    sec[1].data = tr->vol_e;
    if (key != NULL) {
        *key = gr_transport_key(tr);
    }
    return 2;
}

void gr_renderer_fields_loaded(gr_renderer *r)
{
    r->fields_ready = 1;
    r->stats.fields_loaded = 1;
}

gr_status gr_renderer_load_fields(gr_renderer *r, const void *data, size_t len,
                                  gr_cache_result *why, gr_error *err)
{
    gr_cache_section sec[GR_RENDER_SECTIONS];
    uint64_t key = 0;
    int n = gr_renderer_sections(r, sec, &key);
    gr_status st = GR_OK;
    if (n == 0) {
        if (why != NULL) {
            *why = GR_CACHE_ERROR;
        }
        return gr_error_set(err, GR_EINVAL,
                            "renderer: render.method %s uses no precomputed fields",
                            (r->scene->render.method == GR_METHOD_REFERENCE) ? "reference"
                                                                             : "first_light");
    }
    st = gr_cache_parse((const unsigned char *)data, len, "fields", key, sec, n, why, err);
    if (st == GR_OK) {
        gr_renderer_fields_loaded(r);
    } else {
        /* unspecified bytes in the fields: compute them before use */
        r->fields_ready = 0;
    }
    return st;
}

static void precompute_item(gr_renderer *r, uint32_t i)
{
    gr_transport_precompute(&r->tr, i, i + 1u);
}

void gr_renderer_precompute(gr_renderer *r)
{
    if (r->fields_ready) {
        return;
    }
    r->stats.precompute_s =
        run_step(r, "precompute", gr_transport_points(&r->tr), precompute_item);
    r->fields_ready = 1;
}

static void walls_node_item(gr_renderer *r, uint32_t i)
{
    gr_transport_walls_nodes(&r->tr, i, i + 1u);
}

static void walls_cell_item(gr_renderer *r, uint32_t i)
{
    gr_transport_walls_cells(&r->tr, i, i + 1u);
}

static void sun_grid_item(gr_renderer *r, uint32_t i)
{
    gr_transport_sun_grid(&r->tr, i, i + 1u);
}

static void sun_map_item(gr_renderer *r, uint32_t i)
{
    gr_transport_sun_map(&r->tr, i, i + 1u);
}

static void ms_item(gr_renderer *r, uint32_t i)
{
    gr_transport_ms(&r->tr, &r->sky, i, i + 1u);
}

static void sky_light_item(gr_renderer *r, uint32_t v)
{
    gr_shader_prepare_range(&r->fl, v, v + 1u);
}

static void water_light_item(gr_renderer *r, uint32_t v)
{
    gr_shader_prepare_water_range(&r->fl, v, v + 1u);
}

void gr_renderer_prepare(gr_renderer *r)
{
    if (r->prepared) {
        return;
    }
    if (r->has_transport && r->scene->render.method != GR_METHOD_REFERENCE) {
        gr_transport *tr = &r->tr;
        gr_renderer_precompute(r);
        gr_transport_open(tr);
        if (gr_transport_walls_items(tr) > 0) {
            /* the fields read with the rock as a wall (not cached: a few
             * rays a cell) */
            r->stats.walls_s = run_step(r, "walls", gr_transport_walls_items(tr), walls_node_item);
            r->stats.walls_s += run_step(r, "walls", gr_transport_walls_items(tr), walls_cell_item);
            tr->walls_ready = 1;
        }
        if (tr->sun_v != NULL) {
            (void)run_step(r, "sun grid", (uint32_t)(tr->vnx * tr->vnz * tr->vny), sun_grid_item);
        }
        if (tr->sun_map != NULL) {
            r->stats.sun_map_s = run_step(r, "sun map", GR_TR_SUN_MAP, sun_map_item);
            tr->sun_map_ready = 1;
        }
        gr_transport_set_sky(tr, &r->sky);
        /* The multiply scattered light at the grid's nodes: per sky and
         * sun, so never cached; the solver's phases one after the other. */
        r->stats.ms_s = 0;
        while (gr_transport_ms_points(tr) > 0) {
            r->stats.ms_s += run_step(r, "multiple scattering", gr_transport_ms_points(tr), ms_item);
            gr_transport_ms_finish(tr);
        }
    } else if (r->has_transport) {
        gr_transport_set_sky(&r->tr, &r->sky);
    }
    if (r->has_transport) {
        gr_shader_set_transport(&r->fl, &r->tr, r->scene->render.method == GR_METHOD_REFERENCE,
                            r->scene->render.spp);
    }
    r->stats.sky_light_s = run_step(r, "sky light", r->mesh.n_verts, sky_light_item);
    if (r->fl.waterlight != NULL) {
        /* after every vertex's sky light: the water shows that rock */
        r->stats.water_light_s = run_step(r, "water light", r->mesh.n_verts, water_light_item);
    }
    r->prepared = 1;
}

/* ---- a frame ------------------------------------------------------------------------------ */

typedef struct frame_ctx {
    gr_renderer *r;
    gr_raster_frame fr;
    gr_raster_mesh meshes[2]; /* the cave's (if any), then a strip's in each band */
    gr_raster_bins bins;      /* the cave's */
    int n_meshes;             /* the cave's: 0 or 1; the grid is mesh n_meshes */
    gr_real x0, z0, x1, z1; /* the grid's extent */
    gr_image *img;          /* the whole image, or NULL: each thread's band image */
    int band0;              /* the first band of this run */
    int n_bands;
} frame_ctx;

/* Strip j0 .. j0 + rows - 1 (rows of cells) of the grid in thread me's
 * buffers: its vertices (a pure function of their rest positions and the
 * waves, the bits of the whole grid's), their transforms, and its mesh
 * (*m, *rm; the grid's triangle ids, so depth ties break as for the whole
 * grid). Its only failures (a bad grid size, rows out of range) are ruled
 * out by init and the callers. */
static void strip_build(frame_ctx *f, int me, int j0, int rows, gr_mesh *m, gr_raster_mesh *rm)
{
    gr_renderer *r = f->r;
    size_t at = (size_t)me * r->strip_nv;
    uint32_t nv = (uint32_t)(rows + 1) * (uint32_t)r->grid_n;
    (void)gr_water_grid_strip(r->waves, r->grid_n, f->x0, f->z0, f->x1, f->z1, j0, j0 + rows + 1,
                              r->spos + at, r->snrm + at, NULL);
    gr_raster_transform(&f->fr, r->spos + at, nv, r->sxf + at);
    memset(m, 0, sizeof *m);
    m->verts = r->spos + at;
    m->idx = r->strip_idx;
    m->n_verts = nv;
    m->n_tris = (uint32_t)rows * 2u * (uint32_t)(r->grid_n - 1);
    rm->mesh = m;
    rm->normals = r->snrm + at;
    rm->xf = r->sxf + at;
    rm->id_offset = r->mesh.n_tris + ((uint32_t)j0 * 2u * (uint32_t)(r->grid_n - 1));
    rm->what = GR_GB_WATER;
}

/* Work item c: rows of cells [c STRIP_ROWS, +STRIP_ROWS) built, and the
 * first and last band each row's triangles reach (first > last: none),
 * by the binning's own test, so a band that skips a row would have drawn
 * none of its pixels. */
static void classify_item(void *ctx, uint32_t c, int thread)
{
    frame_ctx *f = (frame_ctx *)ctx;
    gr_renderer *r = f->r;
    int j0 = (int)c * r->strip_rows, cells = r->grid_n - 1;
    int rows = (cells - j0 < r->strip_rows) ? (cells - j0) : r->strip_rows, j = 0;
    uint32_t per_row = 2u * (uint32_t)cells, t = 0;
    gr_mesh m;
    gr_raster_mesh rm;
    strip_build(f, thread, j0, rows, &m, &rm);
    for (j = 0; j < rows; j++) {
        int32_t lo = INT32_MAX, hi = -1;
        for (t = (uint32_t)j * per_row; t < ((uint32_t)j + 1u) * per_row; t++) {
            const uint32_t *ix = m.idx + ((size_t)t * 3u);
            int a = 0, b = 0;
            if (gr_raster_tri_bands(&f->fr, r->band_rows, &rm.xf[ix[0]], &rm.xf[ix[1]],
                                    &rm.xf[ix[2]], &a, &b)) {
                lo = (a < lo) ? a : lo;
                hi = (b > hi) ? b : hi;
            }
        }
        r->row_band[2 * (j0 + j)] = lo;
        r->row_band[(2 * (j0 + j)) + 1] = hi;
    }
}

/* The next strip of band b from row *j on: the longest run of rows that
 * reach b, at most strip_rows; 0 when none is left. */
static int next_strip(const gr_renderer *r, int b, int *j, int *j0, int *rows)
{
    int cells = r->grid_n - 1;
    while (*j < cells && !(r->row_band[2 * *j] <= b && b <= r->row_band[(2 * *j) + 1])) {
        (*j)++;
    }
    if (*j >= cells) {
        return 0;
    }
    *j0 = *j;
    while (*j < cells && *j - *j0 < r->strip_rows && r->row_band[2 * *j] <= b &&
           b <= r->row_band[(2 * *j) + 1]) {
        (*j)++;
    }
    *rows = *j - *j0;
    return 1;
}

/* Band b into thread me's G-buffer: the cave from its bins, then every
 * strip of rows reaching b, then the resolve. With more than one strip,
 * a pixel's triangle may be in a strip no longer held, so each strip is
 * built again and resolves its own pixels (the last one, still held,
 * with the cave's and the empty ones). The bytes are gr_raster_band's of
 * the whole grid. */
static gr_status raster_band(frame_ctx *f, int b, int me, gr_error *e)
{
    gr_renderer *r = f->r;
    gr_gbuffer *gb = &r->gbs[me];
    gr_raster_mesh ms[2];
    gr_mesh strip;
    int y0 = b * r->band_rows, y1 = y0 + r->band_rows, g = f->n_meshes;
    int j = 0, j0 = 0, rows = 0, n_strips = 0, last_rows = 0, k = 0;
    gr_status st = GR_OK;
    y1 = (y1 < r->sub_h) ? y1 : r->sub_h;
    if (g > 0) {
        ms[0] = f->meshes[0];
    }
    st = gr_raster_band_open(&f->fr, y0, y1, gb, e);
    if (st == GR_OK && g > 0) {
        st = gr_raster_band_draw_binned(&f->fr, ms, &f->bins, b, gb, e);
    }
    while (st == GR_OK && next_strip(r, b, &j, &j0, &rows)) {
        strip_build(f, me, j0, rows, &strip, &ms[g]);
        st = gr_raster_band_draw(&f->fr, ms, g + 1, g, gb, e);
        last_rows = rows;
        n_strips++;
    }
    if (st != GR_OK) {
        return st;
    }
    if (n_strips <= 1) {
        /* everything it shows is held */
        return gr_raster_band_resolve(&f->fr, ms, g + n_strips, NULL, gb, e);
    }
    {
        gr_raster_subset sel;
        uint32_t per_row = 2u * (uint32_t)(r->grid_n - 1);
        sel.mesh = g;
        sel.id0 = ms[g].id_offset;
        sel.id1 = sel.id0 + ((uint32_t)last_rows * per_row);
        sel.others = 1;
        st = gr_raster_band_resolve(&f->fr, ms, g + 1, &sel, gb, e);
        sel.others = 0;
        for (j = 0, k = 0; st == GR_OK && k + 1 < n_strips; k++) {
            (void)next_strip(r, b, &j, &j0, &rows);
            strip_build(f, me, j0, rows, &strip, &ms[g]);
            sel.id0 = ms[g].id_offset;
            sel.id1 = sel.id0 + ((uint32_t)rows * per_row);
            st = gr_raster_band_resolve(&f->fr, ms, g + 1, &sel, gb, e);
        }
    }
    return st;
}

static void band_item(void *ctx, uint32_t i, int me)
{
    frame_ctx *f = (frame_ctx *)ctx;
    gr_renderer *r = f->r;
    int b = f->band0 + (int)i;
    int s = r->scene->render.samples;
    int h = r->scene->image.height;
    /* Into the whole image, or into band image i of this run (a run has
     * at most one band a band image, handed to the callback in order). */
    gr_image *out = (f->img != NULL) ? f->img : &r->bands[i];
    int rows = (r->d.primary == GR_PRIMARY_RASTER) ? (r->band_rows / s) : BAND_ROWS;
    int y_first = (f->img != NULL) ? 0 : (b * rows);
    if (r->d.primary == GR_PRIMARY_RASTER) {
        gr_error e;
        double ta = now(r), tb = 0;
        gr_status st = raster_band(f, b, me, &e);
        tb = now(r);
        r->raster_s[me] += tb - ta;
        if (st == GR_OK) {
            gr_shader_shade_gbuffer_blocks(&r->fl, &r->gbs[me], out, y_first,
                                           (r->keep != NULL) ? (void *)(r->keep + ((size_t)me * r->keep_bytes))
                                                             : NULL);
            r->shade_s[me] += now(r) - tb;
        } else if (r->fail[me].code == GR_OK || b < r->fail_band[me]) {
            r->fail[me] = e;
            r->fail[me].code = st;
            r->fail_band[me] = b;
        }
    } else {
        int y0 = b * BAND_ROWS;
        int y1 = (y0 + BAND_ROWS < h) ? (y0 + BAND_ROWS) : h;
        double ta = now(r);
        gr_shader_render_rows_blocks(&r->fl, y0, y1, out, y_first,
                                     (r->keep != NULL) ? (void *)(r->keep + ((size_t)me * r->keep_bytes))
                                                       : NULL);
        r->shade_s[me] += now(r) - ta;
    }
    /* by band index, not a shared count (threads would race on it): the
     * display may step back a little when bands finish out of order */
    progress(r, "rendering", (double)(b + 1) / (double)(f->n_bands + 1));
}

/* The frame's per-frame set-up: waves, grid, transform, bins. */
static gr_status frame_begin(gr_renderer *r, double t, frame_ctx *f, gr_error *err)
{
    const gr_scene *s = r->scene;
    int i = 0;
    gr_status st = GR_OK;
    memset(f, 0, sizeof *f);
    f->r = r;
    gr_renderer_prepare(r);
    gr_waves_update(r->waves, t);
    for (i = 0; i < r->n_threads; i++) {
        r->raster_s[i] = r->shade_s[i] = 0.0;
    }
    gr_shader_set_waves(&r->fl, r->waves);
    if (r->d.primary != GR_PRIMARY_RASTER) {
        f->n_bands = (s->image.height + BAND_ROWS - 1) / BAND_ROWS;
        return GR_OK;
    }
    f->n_bands = (r->sub_h + r->band_rows - 1) / r->band_rows;
    gr_water_grid_extent(&r->fl.sub, GRID_REACH, &f->x0, &f->z0, &f->x1, &f->z1);
    f->x0 -= GRID_PAD;
    f->z0 -= GRID_PAD;
    f->x1 += GRID_PAD;
    f->z1 += GRID_PAD;
    st = gr_raster_frame_init(&f->fr, &r->fl.sub, NULL, err);
    if (st != GR_OK) {
        return st;
    }
    if (r->mesh.n_tris > 0) {
        gr_raster_transform(&f->fr, r->mesh.verts, r->mesh.n_verts, r->xf_cave);
        f->meshes[0].mesh = &r->mesh;
        f->meshes[0].normals = r->fl.normals;
        f->meshes[0].xf = r->xf_cave;
        f->meshes[0].id_offset = 0;
        f->meshes[0].what = GR_GB_ROCK;
        f->n_meshes = 1;
        /* Once per frame, so each band walks only the cave's triangles
         * that reach it instead of all of them (the same bytes as
         * gr_raster_band). */
        st = gr_raster_bin(&f->fr, f->meshes, 1, r->band_rows, r->bin_mem, r->bin_size, &f->bins,
                           err);
        if (st != GR_OK) {
            return st;
        }
    }
    /* The grid's rows of cells and the bands they reach, a strip a work
     * item; the bands then build the strips they need. */
    run(r, (uint32_t)((r->grid_n - 1 + r->strip_rows - 1) / r->strip_rows), classify_item, f);
    return GR_OK;
}

/* Runs bands [b0, b0 + n) and reports the failure of the lowest band (the
 * same error for any schedule). */
static gr_status frame_run(gr_renderer *r, frame_ctx *f, int b0, int n, gr_error *err)
{
    int i = 0, lo = -1;
    for (i = 0; i < r->n_threads; i++) {
        gr_error_clear(&r->fail[i]);
        r->fail_band[i] = 0;
    }
    f->band0 = b0;
    run(r, (uint32_t)n, band_item, f);
    for (i = 0; i < r->n_threads; i++) {
        if (r->fail[i].code != GR_OK && (lo < 0 || r->fail_band[i] < r->fail_band[lo])) {
            lo = i;
        }
    }
    if (lo >= 0) {
        if (err != NULL) {
            *err = r->fail[lo];
        }
        return r->fail[lo].code;
    }
    return GR_OK;
}

/* The frame's raster and shade seconds, summed over the threads. */
static void sum_timers(gr_renderer *r)
{
    int i = 0;
    r->stats.raster_s = r->stats.shade_s = 0.0;
    for (i = 0; i < r->n_threads; i++) {
        r->stats.raster_s += r->raster_s[i];
        r->stats.shade_s += r->shade_s[i];
    }
}

gr_status gr_renderer_frame(gr_renderer *r, double t, gr_image *img, gr_error *err)
{
    frame_ctx f;
    gr_status st = GR_OK;
    if (img == NULL || img->rgb == NULL || img->width != r->scene->image.width ||
        img->height != r->scene->image.height) {
        return gr_error_set(err, GR_EINVAL, "renderer: the image is not %d x %d",
                            r->scene->image.width, r->scene->image.height);
    }
    st = frame_begin(r, t, &f, err);
    if (st != GR_OK) {
        return st;
    }
    f.img = img;
    progress(r, "rendering", 0.0);
    st = frame_run(r, &f, 0, f.n_bands, err);
    progress(r, "rendering", 1.0);
    sum_timers(r);
    return st;
}

int gr_renderer_band_rows(const gr_renderer *r)
{
    return r->bands[0].height;
}

gr_status gr_renderer_frame_bands(gr_renderer *r, double t, gr_band_fn band, void *user,
                                  gr_error *err)
{
    frame_ctx f;
    gr_status st = GR_OK;
    int b = 0, rows = r->bands[0].height, h = r->scene->image.height;
    if (band == NULL) {
        return gr_error_set(err, GR_EINVAL, "renderer: no band callback given");
    }
    st = frame_begin(r, t, &f, err);
    if (st != GR_OK) {
        return st;
    }
    f.img = NULL;
    progress(r, "rendering", 0.0);
    /* As many bands at a time as there are band images (one a thread);
     * then handed to the callback in order. The timers add up over the
     * runs. */
    for (b = 0; b < f.n_bands && st == GR_OK; b += r->n_threads) {
        int n = (f.n_bands - b < r->n_threads) ? (f.n_bands - b) : r->n_threads, i = 0;
        st = frame_run(r, &f, b, n, err);
        for (i = 0; i < n && st == GR_OK; i++) {
            gr_image part = r->bands[i];
            int y0 = (b + i) * rows;
            part.height = (y0 + rows <= h) ? rows : (h - y0);
            st = band(user, &part, y0, err);
        }
    }
    progress(r, "rendering", 1.0);
    sum_timers(r);
    return st;
}
