/*
 * gr_test.h - helpers shared by the cmocka test programs (tests/support/,
 * linked into every test). Every function here reports a failure through
 * cmocka (the running test fails); none returns an error code for the
 * caller to check unless it says so.
 *
 * Include it after <cmocka.h> (which itself needs <stdarg.h>, <stddef.h>,
 * <setjmp.h> and <stdint.h> first).
 */
#ifndef GR_TEST_H
#define GR_TEST_H

#include <stddef.h>
#include <stdint.h>

#include "grotto/core.h"
#include "grotto/geom.h"
#include "grotto/scene.h"
#include "grotto/sky.h"
#include "grotto/transport.h"

/* ---- a temporary directory per test program --------------------------------- */

/* The directory made by gr_test_tmpdir_setup ("/tmp/grotto-test-XXXXXX"
 * filled in), without a trailing slash; "" before setup and after teardown. */
const char *gr_test_tmpdir(void);

/* A cmocka group (or test) setup: makes a fresh directory with mkdtemp.
 * Returns 0, or -1 if it cannot be made. state is not used. */
int gr_test_tmpdir_setup(void **state);

/* A cmocka group (or test) teardown: removes the directory made by
 * gr_test_tmpdir_setup and everything in it (depth first, links not
 * followed; no shell). Returns 0, or -1 if something could not be removed.
 * Nothing to do (returns 0) when no directory was made. state is not used. */
int gr_test_tmpdir_teardown(void **state);

/* ---- whole files ------------------------------------------------------------ */

/* The whole contents of path in a malloc'ed buffer (one NUL byte past the
 * end, not counted), its size in *n. NULL, with *n = 0, when the file cannot
 * be opened; a failure to size, allocate or read it fails the test. The
 * caller frees the buffer. */
unsigned char *gr_test_read_file(const char *path, size_t *n);

/* Creates or replaces path with the n bytes at d (binary). Fails the test
 * unless the file opens, every byte is written and it closes cleanly. */
void gr_test_write_file(const char *path, const void *d, size_t n);

/* ---- a counting allocator that can fail the Nth call ------------------------- */

/* Bookkeeping for gr_test_count_realloc. Zero it (memset) before use; set
 * fail_at to make one call fail. */
typedef struct gr_test_counter {
    long calls;   /* allocations and resizes so far (frees not counted) */
    long fail_at; /* 1-based call that fails (returns NULL); 0 = never */
    long live;    /* bytes outstanding */
    long blocks;  /* blocks outstanding */
} gr_test_counter;

/* A gr_allocator realloc over the C library for ud, a gr_test_counter.
 * new_size 0 frees p (NULL allowed) and returns NULL. Otherwise counts the
 * call, and returns NULL (p untouched) if it is call number fail_at, else
 * realloc(p, new_size). live and blocks follow every success and free. */
void *gr_test_count_realloc(void *ud, void *p, size_t old_size, size_t new_size);

/* ---- numbers ---------------------------------------------------------------- */

/* Fails the test, with "got G, want W (tol T)", unless |got - want| <= tol
 * (so also when either is NaN). */
void gr_test_assert_near(double got, double want, double tol);

/* (x, y, z) normalised in double, then rounded to float. */
gr_vec3 gr_test_unit(double x, double y, double z);

/* A ray from o along d (not normalised) for t in [tmin, tmax]. */
gr_ray gr_test_ray(gr_vec3 o, gr_vec3 d, float tmin, float tmax);

/* The tests' own Fresnel equations, in double and independent of the
 * library's optics: the unpolarised reflectance of light at incidence
 * cosine cos_i going from index n_i into n_t; 1 beyond the critical angle. */
double gr_test_fresnel(double cos_i, double n_i, double n_t);

/* ---- reproducible random numbers -------------------------------------------- */

/* Sets the state of the generator below (0 when a program starts). The
 * sequence after a given seed is the same on every platform. */
void gr_test_seed(uint64_t seed);

/* The next number in [0, 1): gr_hash_unit(gr_hash64(++state)). */
float gr_test_rnd(void);

/* The next number in [-1, 1): 2 gr_test_rnd() - 1. */
float gr_test_rnds(void);

/* A random unit direction, uniform on the sphere (rejection from the cube),
 * from the same generator. */
gr_vec3 gr_test_rnd_dir(void);

/* One step of FNV-1a over the 4 bytes of w, fed as an integer (low byte
 * first): a checksum independent of the machine's byte order. */
uint64_t gr_test_fnv_word(uint64_t h, uint32_t w);

/* ---- a scene's world for the shading tests ----------------------------------- */

/* What gr_shader_init needs besides the scene: the cave's mesh and BVH, the
 * per-vertex arrays first light fills, and the sky. */
typedef struct gr_test_world {
    gr_scene scene;
    gr_vec3 *verts, *normals;
    uint32_t *idx;
    gr_real *skyvis;
    gr_mesh mesh;
    gr_sky sky;
    void *tree, *scratch; /* the BVH's memory */
    gr_bvh *bvh;          /* NULL for a scene without a cave */
} gr_test_world;

/* After w->scene is set (the rest of *w zeroed): the built-in cave's
 * mesh when scene.cave.builtin, its BVH, the per-vertex arrays and the
 * sky. Any failure fails the test. */
void gr_test_world_build(gr_test_world *w);

/* Frees what gr_test_world_build allocated. */
void gr_test_world_free(gr_test_world *w);

/* The transport of scene s over mesh (no BVH) in memory of its own size,
 * 16-aligned, at *mem (the caller frees it); not yet precomputed. Any
 * failure fails the test. */
void gr_test_transport_init(gr_transport *tr, void **mem, const gr_scene *s, const gr_mesh *mesh);

#endif
