/*
 * grotto/render.h - the whole pipeline in one object: the cave (the built-in
 * one built in place, or the caller's mesh), its BVH, the sky, the paper's
 * precomputed fields (computed, or loaded from the cache's bytes: a board
 * has no file system), the sky light on the rock, the waves, the
 * rasterizer's bands and the shading, in one block of memory the caller
 * gives. The `grotto` program is built on it; so are demos/hello.c and
 * demos/board.c (no heap, fields from a blob in flash).
 *
 *   gr_renderer r;
 *   size_t n = 0;
 *   gr_renderer_size(&desc, &n, &err);          how many bytes
 *   gr_renderer_init(&r, &desc, mem, n, &err);  mem: n bytes, any alignment
 *   gr_renderer_load_fields(&r, blob, len, ...) optional: else precomputed
 *   gr_renderer_frame(&r, t, &img, &err);       or gr_renderer_frame_bands
 *
 * Threads are optional, through gr_threads: the renderer hands out work
 * items and the caller's hook runs them (the CLI with OpenMP; a board runs
 * them in order). Every item writes its own output, and random numbers
 * are hashes of the pixel or point, never of the schedule: the same bits
 * for any number of threads.
 *
 * Freestanding: no file, no allocation, no printing.
 */
#ifndef GROTTO_RENDER_H
#define GROTTO_RENDER_H

#include "grotto/cache.h"
#include "grotto/core.h"
#include "grotto/geom.h"
#include "grotto/image.h"
#include "grotto/raster.h"
#include "grotto/scene.h"
#include "grotto/shade.h"
#include "grotto/sky.h"
#include "grotto/transport.h"
#include "grotto/water.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One work item: body(ctx, i, thread), thread in [0, gr_threads.n). */
typedef void (*gr_task_fn)(void *ctx, uint32_t i, int thread);

/* The thread hook. run(user, n_items, body, ctx) must call body(ctx, i,
 * thread) exactly once for every i in [0, n_items), in any order and on
 * any threads, passing as thread the index in [0, n) of the thread that
 * runs it (two items given the same index must never run at the same
 * time: each index owns a G-buffer), and return when all are done. run
 * NULL: the items run in order on the caller's thread, as thread 0. */
typedef struct gr_threads {
    int n; /* threads, >= 1 (0 is taken as 1) */
    void (*run)(void *user, uint32_t n_items, gr_task_fn body, void *ctx);
    void *user;
} gr_threads;

/* How the renderer finds what each pixel sees. */
typedef enum gr_primary {
    GR_PRIMARY_RASTER = 0, /* the scanline rasterizer: wave grid and cave (docs/raster.md) */
    GR_PRIMARY_RAYCAST     /* a camera ray per sample against the BVH and y = 0 */
} gr_primary;

/* Progress of a long step: what ("precompute", "sun map", "multiple
 * scattering", "sky light", "rendering"), fraction exactly 0 when it
 * begins and 1 when it ends (both on the caller's thread), values strictly
 * between from the threads running items, not always increasing (serialise
 * inside the hook if the threads run at once). */
typedef void (*gr_progress_fn)(void *user, const char *what, double fraction);

typedef struct gr_renderer_desc {
    const gr_scene *scene;   /* validated (gr_scene_validate); must outlive the renderer */
    /* The cave when the scene's is an OBJ (the caller loads it, e.g.
     * gr_obj_load, and keeps it alive); NULL for the built-in cave (built
     * in the renderer's memory) and for the open sea (cave.none). */
    const gr_mesh *mesh;
    /* The sky's map when scene->sky.kind is GR_SKY_ENVMAP, else NULL. */
    const gr_envmap *envmap;
    gr_primary primary;      /* default (0) the rasterizer */
    gr_aov aov;              /* what the image shows; default (0) beauty */
    gr_threads threads;      /* {0}: one thread, serial */
    gr_progress_fn progress; /* NULL: none */
    void *progress_user;
    /* A clock in seconds for the per-phase timings (gr_renderer_stats);
     * NULL: they stay 0. */
    double (*clock)(void);
} gr_renderer_desc;

/* Seconds each phase took (zero without desc.clock) and what ran. */
typedef struct gr_renderer_stats {
    double bvh_s, precompute_s, walls_s, sun_map_s, ms_s, sky_light_s, water_light_s;
    double raster_s, shade_s; /* the last frame's, summed over threads */
    int fields_loaded;        /* 1: the fields came from gr_renderer_load_fields */
    size_t bytes;             /* the memory block's size */
} gr_renderer_stats;

/* The block's parts; every pointer is into the caller's memory. */
typedef struct gr_renderer {
    gr_renderer_desc d;
    const gr_scene *scene;
    gr_mesh mesh;            /* the cave (the built-in one lives in the block) */
    const gr_bvh *bvh;       /* NULL when the cave is empty */
    gr_sky sky;
    gr_shader fl;
    gr_transport tr;         /* used when has_transport */
    int has_transport;       /* render.method fast or reference */
    int fields_ready;        /* the fast path's fields are computed or loaded */
    int prepared;            /* sun map, sky fit, photons, sky light done */
    gr_waves *waves;
    int n_threads;
    /* the frame */
    int grid_n;              /* the water grid's vertices a side */
    int strip_rows;          /* rows of its cells a strip holds */
    size_t strip_nv;         /* a strip's vertices */
    uint32_t *strip_idx;     /* a strip's triangles (every strip's) */
    int32_t *row_band;       /* per row of cells: the first and last band it reaches */
    gr_vec3 *spos, *snrm;    /* per thread: a strip's vertices and normals */
    gr_raster_vertex *sxf;   /* per thread: their transforms */
    gr_raster_vertex *xf_cave;
    void *bin_mem;           /* the cave's bins */
    size_t bin_size;
    int sub_w, sub_h, band_rows;
    gr_gbuffer *gbs;         /* one a thread */
    gr_image *bands;         /* one band image a thread (gr_renderer_frame_bands) */
    unsigned char *keep;     /* per thread keep_bytes: render.transmission_tol's
                                rows (NULL: every pixel marches) */
    size_t keep_bytes;
    double *raster_s, *shade_s; /* per thread */
    gr_error *fail;          /* per thread: its band's failure, if any */
    int *fail_band;          /* and that band */
    gr_renderer_stats stats;
} gr_renderer;

/* Bytes gr_renderer_init needs for desc (the mesh, the BVH, the fields,
 * the waves, the grid and one G-buffer and band image a thread). GR_OK,
 * or GR_EINVAL / GR_ERANGE with the reason. */
GR_API gr_status gr_renderer_size(const gr_renderer_desc *desc, size_t *bytes, gr_error *err);

/* Sets r up in mem[0 .. size) (gr_renderer_size bytes, any alignment):
 * builds the built-in cave and the BVH, the sky, the transport's grids and
 * tables, the waves. Runs no precompute. GR_OK or an error (nothing to
 * free either way: r holds no resource but mem). */
GR_API gr_status gr_renderer_init(gr_renderer *r, const gr_renderer_desc *desc, void *mem,
                                  size_t size, gr_error *err);

/* The fast path's fields as cache sections (at most GR_RENDER_SECTIONS)
 * and their key (gr_transport_key), for a caller that keeps them in a file
 * (gr_cache_read / gr_cache_write of grotto/io.h); returns the number of
 * sections, 0 when the method needs no fields (first light, reference).
 * After reading them into the sections, call gr_renderer_fields_loaded. */
#define GR_RENDER_SECTIONS 2
GR_API int gr_renderer_sections(gr_renderer *r, gr_cache_section sec[GR_RENDER_SECTIONS],
                                uint64_t *key);
GR_API void gr_renderer_fields_loaded(gr_renderer *r);

/* Loads the fields from cache bytes in memory (gr_cache_parse: a blob in
 * flash, say). GR_OK, or the parse's error (*why says what; r's fields are
 * then not ready, and the next step precomputes them). why may be NULL. */
GR_API gr_status gr_renderer_load_fields(gr_renderer *r, const void *data, size_t len,
                                         gr_cache_result *why, gr_error *err);

/* Precomputes the fields if they are neither loaded nor computed (the
 * paper's precompute: rays through the BVH; items on the threads). */
GR_API void gr_renderer_precompute(gr_renderer *r);

/* What depends on the sky and the sun, once: the precompute if it is due,
 * the sun's grid or map, the sky fitted under the water, the
 * multiple-scattering photons, the sky light on the rock. The first frame
 * runs it if the caller did not. */
GR_API void gr_renderer_prepare(gr_renderer *r);

/* Renders the frame at time t (seconds, for the waves) into img (the
 * scene's width x height; linear radiance of desc.aov). GR_OK or an error
 * (GR_EINVAL: img of another size). */
GR_API gr_status gr_renderer_frame(gr_renderer *r, double t, gr_image *img, gr_error *err);

/* The same frame in bands of rows, so no full image need exist: band(user,
 * rows, y0) gets rows y0 .. y0 + rows->height - 1 (rows->width = the
 * scene's width), in order from the top, on the caller's thread; a status
 * other than GR_OK stops the frame and is returned (with err as band set
 * it). The bytes are those gr_renderer_frame gives. */
typedef gr_status (*gr_band_fn)(void *user, const gr_image *rows, int y0, gr_error *err);
GR_API gr_status gr_renderer_frame_bands(gr_renderer *r, double t, gr_band_fn band, void *user,
                                         gr_error *err);

/* Rows a band holds (the height of gr_band_fn's images, the last one
 * perhaps fewer). */
GR_API int gr_renderer_band_rows(const gr_renderer *r);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_RENDER_H */
