/*
 * cli.h - shared pieces of the grotto program (not part of the library).
 */
#ifndef GROTTO_CLI_H
#define GROTTO_CLI_H

#include "grotto/geom.h"
#include "grotto/io.h"
#include "grotto/scene.h"
#include "grotto/sky.h"
#include "grotto/raster.h"
#include "grotto/shade.h"
#include "grotto/water.h"

/* Exit codes: 0 success, 1 a runtime failure (out of memory, cannot write
 * the output), 2 a usage or input error. */
enum { EXIT_RUNTIME = 1, EXIT_INPUT = 2 };

/* Prints "grotto: <msg>" on one line of stderr and returns the exit code
 * for status st (input errors 2, runtime errors 1). */
int cli_fail(gr_status st, const char *msg);
/* Same, for a usage error: always 2, with a hint to --help. */
int cli_usage(const char *fmt, const char *arg);

/* Scene options shared by the commands that read a scene. */
typedef struct cli_scene_opts {
    const char *path;      /* NULL: the built-in scene */
    const char *sets[256]; /* --set assignments in order */
    int n_sets;
} cli_scene_opts;

/* Loads the scene (or the built-in one), applies the --set overrides,
 * validates. Returns GR_OK or an error in err. */
gr_status cli_load_scene(const cli_scene_opts *o, gr_scene *s, gr_error *err);

/* Everything a scene points at, loaded: the cave mesh and the sky. */
typedef struct cli_world {
    gr_mesh mesh;
    gr_mesh_data obj;        /* when the cave came from an OBJ file */
    gr_vec3 *builtin_verts;  /* when it is the built-in cave */
    uint32_t *builtin_idx;
    gr_envmap envmap;        /* when the sky is an environment map */
    void *bvh_mem;           /* the BVH's tree memory (posix_memalign) */
    const gr_bvh *bvh;       /* over mesh; NULL when the mesh is empty */
    gr_sky sky;
} cli_world;

/* Loads the cave and the sky and builds the cave's BVH. */
gr_status cli_load_world(const gr_scene *s, cli_world *w, gr_error *err);
void cli_free_world(cli_world *w);

/* Progress on stderr: only when stderr is a terminal and not quiet. */
typedef struct cli_progress {
    int enabled;
    const char *what;
    double start, last;
} cli_progress;

void cli_progress_begin(cli_progress *p, const char *what, int quiet);
void cli_progress_update(cli_progress *p, double fraction);
void cli_progress_end(cli_progress *p);
double cli_now(void);

/* Builds the BVH of mesh into fresh memory (*tree, 16-byte aligned; free
 * with free()). Scratch memory is freed before it returns. */
gr_status cli_build_bvh(const gr_mesh *mesh, void **tree, gr_bvh **bvh, gr_error *err);
/* Parses the whole string s as a decimal integer in [lo, hi] into *out;
 * 1 on success, 0 otherwise (*out untouched). */
int cli_parse_int(const char *s, long lo, long hi, int *out);

/* Every allocation of the program goes through these (or cli_allocator
 * for io/ readers), so that a test can make the Nth one fail:
 * GROTTO_FAIL_ALLOC=N (docs/robustness.md). NULL on failure; free with
 * free(). cli_alloc16: aligned to 16 (posix_memalign). */
void *cli_malloc(size_t n);
void *cli_calloc(size_t n, size_t size);
void *cli_alloc16(size_t n);
const gr_allocator *cli_allocator(void);
/* *out = a * b; 0 (and *out untouched) if it overflows size_t. */
int cli_mul(size_t a, size_t b, size_t *out);

/* One frame of `grotto render` (frame.c): waves, primary visibility by
 * ray casting or by the rasterizer, shading. */
typedef struct cli_frame {
    const gr_scene *scene;
    cli_world *w;
    gr_first_light *fl;
    int raster;                      /* 1: rasterize the grid and the cave */
    int n_threads;
    void *waves_mem;
    gr_waves *waves;
    int grid_n;                      /* vertices per side of the grid */
    gr_vec3 *gpos, *gnrm;            /* the grid's vertices and normals */
    uint32_t *gidx;
    gr_mesh grid;
    gr_raster_vertex *xf_cave, *xf_grid; /* transformed vertices */
    gr_gbuffer *gbs;          /* one G-buffer band per thread */
    void **gb_mem;
    void *bin_mem;            /* gr_raster_bin's memory, sized once */
    size_t bin_size;
    int sub_w, sub_h;         /* the sample grid: S width x S height */
    int band_rows;            /* sample rows a raster band (whole pixel rows) */
    /* --stats: seconds of the last frame's rasterizing and shading, per
     * thread (summed over its bands) */
    double *raster_s, *shade_s;
} cli_frame;

gr_status cli_frame_init(cli_frame *f, const gr_scene *s, cli_world *w, gr_first_light *fl,
                         int raster, int n_threads, gr_error *err);
gr_status cli_frame_render(cli_frame *f, double t, gr_image *img, cli_progress *prog,
                           gr_error *err);
void cli_frame_free(cli_frame *f);

/* The paper's transmission for `grotto render` (transport_cmd.c): the
 * fields loaded from the cache file or precomputed (and then saved to
 * it), and the sky projected. */
typedef struct cli_transport {
    gr_transport tr;
    void *mem;
    double precompute_s; /* seconds spent precomputing; 0 if loaded */
    double ms_s;         /* seconds spent on the multiple-scattering grid */
    double sunmap_s;     /* seconds spent on the sun map */
    int loaded;          /* 1: the fields came from the cache file */
} cli_transport;

/* cache: a path or NULL (always precompute, never save). A stale or
 * damaged cache file is recomputed with a one-line notice on stderr
 * (even when quiet); failing to save it is a notice too, not an error. */
gr_status cli_transport_setup(cli_transport *ct, const gr_scene *s, cli_world *w,
                              const char *cache, int n_threads, int quiet, gr_error *err);
void cli_transport_free(cli_transport *ct);

int cli_render(int argc, char **argv);
int cli_scene(int argc, char **argv);
int cli_mesh(int argc, char **argv);
int cli_bench(int argc, char **argv);
void cli_help_render(void);
void cli_help_scene(void);
void cli_help_mesh(void);
void cli_help_bench(void);

#endif /* GROTTO_CLI_H */
