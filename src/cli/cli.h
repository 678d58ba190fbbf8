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
#include "grotto/render.h"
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

/* --quality auto (quality.c): the cheapest level of the precompute's
 * settings whose expected error on the scene, by a pilot against the
 * next level, is at most max_error; the choice and what the pilot
 * measured. */
typedef struct cli_quality {
    int level, n_levels, met, pilot_w, pilot_h;
    double max_error, expected, pilot_s;
} cli_quality;

/* Loads the cave and the sky and builds the cave's BVH. */
gr_status cli_load_world(const gr_scene *s, cli_world *w, gr_error *err);
/* Only the files: the OBJ cave (w->mesh, w->obj) and the env map; the
 * built-in cave, the sky and the BVH are the renderer's (grotto/render.h). */
gr_status cli_load_files(const gr_scene *s, cli_world *w, gr_error *err);
void cli_free_world(cli_world *w);

/* Sets s's floor and volume grids, rays, SH bands and steps to the
 * cheapest level of quality.c's ladder whose pilot error is at most
 * max_error (else the last level), over the files of w (cli_load_files). */
gr_status cli_quality_auto(gr_scene *s, cli_world *w, double max_error, int threads,
                           cli_quality *q, gr_error *err);

/* Progress on stderr: only when stderr is a terminal and not quiet. */
typedef struct cli_progress {
    int enabled;
    const char *what;
    double start, last;
} cli_progress;

/* The renderer's progress hook (gr_progress_fn) over a cli_progress. */
typedef struct cli_progress_hooked {
    cli_progress p;
    int quiet;
    double best;
} cli_progress_hooked;
void cli_progress_hook(void *user, const char *what, double fraction);
/* The renderer's thread hook: OpenMP over *n threads (serial without it);
 * *n must outlive the renderer. */
gr_threads cli_threads(int *n);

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

int cli_render(int argc, char **argv);
int cli_scene(int argc, char **argv);
int cli_mesh(int argc, char **argv);
int cli_bench(int argc, char **argv);
void cli_help_render(void);
void cli_help_scene(void);
void cli_help_mesh(void);
void cli_help_bench(void);

#endif /* GROTTO_CLI_H */
