/*
 * test_scene.c - the scene-file parser: every error kind with its exact
 * one-line message and line number, the round trip format -> parse (bit for
 * bit), --set overrides, the value forms (grey RGB, comments, CRLF, quotes,
 * the two sun forms), loading and path resolution, and the demo scenes
 * (run from the repository root, so the demos/ scene files are found).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "grotto/io.h"
#include "grotto/scene.h"
#include "gr_test.h"

/* ---- helpers --------------------------------------------------------------- */

/* Bit-for-bit equality of two scenes, ignoring the bookkeeping that says
 * where things came from (source, base_dir, the path lines). gr_scene has
 * no padding (all members 4-byte scalars or 512-byte strings), and every
 * writer NUL-pads its strings, so memcmp is exact. */
static int scene_same(const gr_scene *a, const gr_scene *b)
{
    gr_scene x = *a, y = *b;
    memset(x.source, 0, sizeof x.source);
    memset(y.source, 0, sizeof y.source);
    memset(x.base_dir, 0, sizeof x.base_dir);
    memset(y.base_dir, 0, sizeof y.base_dir);
    x.cave.obj_line = y.cave.obj_line = 0;
    x.sky.envmap_line = y.sky.envmap_line = 0;
    return memcmp(&x, &y, sizeof x) == 0;
}

static void assert_scene_same(const gr_scene *a, const gr_scene *b)
{
    if (!scene_same(a, b)) {
        static char fa[8192], fb[8192];
        gr_scene_format(a, fa, sizeof fa);
        gr_scene_format(b, fb, sizeof fb);
        fail_msg("scenes differ:\n--- got\n%s--- want\n%s", fa, fb);
    }
}

static gr_status parse_str(const char *text, gr_scene *s, gr_error *err)
{
    gr_scene_default(s);
    return gr_scene_parse(text, strlen(text), "scene.ini", s, err);
}

/* Parses text on top of the defaults; expects failure with code and the
 * exact message. */
static void expect_error_len(const char *text, size_t len, gr_status code, const char *msg)
{
    gr_scene s, before;
    gr_error err;
    gr_status st;
    gr_scene_default(&s);
    before = s;
    st = gr_scene_parse(text, len, "scene.ini", &s, &err);
    if (st == GR_OK) {
        fail_msg("accepted:\n%s", text);
    }
    if (strcmp(err.msg, msg) != 0) {
        fail_msg("message\n  got:  %s\n  want: %s", err.msg, msg);
    }
    assert_int_equal(st, code);
    assert_int_equal(err.code, code);
    /* On failure the scene is untouched. */
    assert_memory_equal(&s, &before, sizeof s);
}

static void expect_error(const char *text, gr_status code, const char *msg)
{
    expect_error_len(text, strlen(text), code, msg);
}

static void expect_set_error(const char *assignment, gr_status code, const char *msg)
{
    gr_scene s, before;
    gr_error err;
    gr_status st;
    gr_scene_default(&s);
    before = s;
    st = gr_scene_set(&s, assignment, &err);
    if (st == GR_OK) {
        fail_msg("accepted --set %s", assignment);
    }
    if (strcmp(err.msg, msg) != 0) {
        fail_msg("message\n  got:  %s\n  want: %s", err.msg, msg);
    }
    assert_int_equal(st, code);
    assert_memory_equal(&s, &before, sizeof s);
}

static void set_ok(gr_scene *s, const char *assignment)
{
    gr_error err;
    if (gr_scene_set(s, assignment, &err) != GR_OK) {
        fail_msg("--set %s: %s", assignment, err.msg);
    }
}

static void assert_vec(gr_vec3 v, float x, float y, float z)
{
    if (!(v.x == x && v.y == y && v.z == z)) {
        fail_msg("got (%.9g %.9g %.9g), want (%.9g %.9g %.9g)", (double)v.x, (double)v.y,
                 (double)v.z, (double)x, (double)y, (double)z);
    }
}

/* format -> parse on top of a different scene must give *s back exactly. */
static void assert_round_trip(const gr_scene *s)
{
    static char buf[16384];
    gr_scene back;
    gr_error err;
    size_t n = gr_scene_format(s, buf, sizeof buf);
    assert_true(n < sizeof buf);
    assert_int_equal(strlen(buf), n);
    /* Start from a scene that differs everywhere it can. */
    gr_scene_default(&back);
    back.sun.from_angles = !s->sun.from_angles;
    back.camera.vfov = 12.0f;
    back.render.seed = 99u;
    back.cave.builtin = 0;
    back.cave.none = 1;
    back.image.exposure_auto = !s->image.exposure_auto;
    back.image.exposure = 3.0f;
    back.image.tone = (s->image.tone == GR_TONE_FILMIC) ? GR_TONE_CLAMP : GR_TONE_FILMIC;
    if (gr_scene_parse(buf, n, "formatted", &back, &err) != GR_OK) {
        fail_msg("%s\n%s", err.msg, buf);
    }
    assert_scene_same(&back, s);
}

/* ---- errors ---------------------------------------------------------------- */

static void test_error_sections(void **state)
{
    (void)state;
    expect_error("[watr]\n", GR_EFORMAT,
                 "scene.ini:1: unknown section [watr] (known: camera, image, sun, sky, water, "
                 "waves, cave, render)");
    expect_error("# a comment\n\n[water]\n[Water]\n", GR_EFORMAT,
                 "scene.ini:4: unknown section [Water] (known: camera, image, sun, sky, water, "
                 "waves, cave, render)");
    expect_error("[water\n", GR_EFORMAT,
                 "scene.ini:1: malformed section header (expected '[name]')");
    expect_error("[water] junk\n", GR_EFORMAT,
                 "scene.ini:1: malformed section header (expected '[name]')");
    expect_error("\n\nior = 1.3\n", GR_EFORMAT, "scene.ini:3: key outside any section");
    expect_error("[water]\njunk\n", GR_EFORMAT,
                 "scene.ini:2: expected 'key = value' or '[section]'");
    expect_error("[water]\n = 3\n", GR_EFORMAT, "scene.ini:2: missing key before '='");
}

static void test_error_keys(void **state)
{
    (void)state;
    expect_error("[water]\nior = 1.3\n\n\n\n\n\n\n\n\n\niorr = 1.3\n", GR_EFORMAT,
                 "scene.ini:12: unknown key 'iorr' in [water] (known: type, ior, sigma_a, sigma_s, g, "
                 "depth, floor_albedo)");
    expect_error("[render]\nbands = 4\n", GR_EFORMAT,
                 "scene.ini:2: unknown key 'bands' in [render] (known: method, threads, seed, "
                 "floor_grid, volume_grid, rays, ms_grid, ms_orders, ms_steps, sh_bands, steps, spp, "
                 "samples, "
                 "extent, interface, occlusion, occluded_reflection, sun_visibility, scatter_sky, "
                 "...)");
    {
        /* A line too long for every key: the list ends at a key, in ", ...". */
        char text[200], want[300], x[121];
        memset(x, 'x', 120);
        x[120] = '\0';
        snprintf(text, sizeof text, "[render]\n%s = 1\n", x);
        snprintf(want, sizeof want,
                 "scene.ini:2: unknown key '%s' in [render] (known: method, threads, seed, "
                 "floor_grid, volume_grid, rays, ms_grid, ms_orders, ...)",
                 x);
        expect_error(text, GR_EFORMAT, want);
    }
    expect_error("[water]\nior = 1.3\ndepth = 3\nior = 1.3\n", GR_EFORMAT,
                 "scene.ini:4: duplicate key water.ior (first given on line 2)");
    /* The same key in two sections of the file is still a duplicate. */
    expect_error("[water]\nior = 1.3\n[sun]\n[water]\nior = 1.4\n", GR_EFORMAT,
                 "scene.ini:5: duplicate key water.ior (first given on line 2)");
    expect_error("[water]\nior =\n", GR_EFORMAT, "scene.ini:2: water.ior: missing value");
    expect_error("[water]\nior =    # nothing\n", GR_EFORMAT,
                 "scene.ini:2: water.ior: missing value");
}

static void test_error_numbers(void **state)
{
    (void)state;
    expect_error("[camera]\n\n[water]\nior = 1.x\n", GR_EFORMAT,
                 "scene.ini:4: water.ior: '1.x' is not a number");
    expect_error("[water]\nior = 1.3x\n", GR_EFORMAT,
                 "scene.ini:2: water.ior: '1.3x' is not a number");
    expect_error("[water]\nior = abc\n", GR_EFORMAT,
                 "scene.ini:2: water.ior: 'abc' is not a number");
    expect_error("[water]\nior = 0x1p0\n", GR_EFORMAT,
                 "scene.ini:2: water.ior: '0x1p0' is not a number");
    expect_error("[water]\nior = 1e\n", GR_EFORMAT, "scene.ini:2: water.ior: '1e' is not a number");
    expect_error("[water]\nior = .\n", GR_EFORMAT, "scene.ini:2: water.ior: '.' is not a number");
    expect_error("[water]\nior = \"1.3\"\n", GR_EFORMAT,
                 "scene.ini:2: water.ior: '\"1.3\"' is not a number");
    expect_error("[water]\nior = nan\n", GR_EFORMAT,
                 "scene.ini:2: water.ior: 'nan' is not a finite number");
    expect_error("[water]\nior = -Infinity\n", GR_EFORMAT,
                 "scene.ini:2: water.ior: '-Infinity' is not a finite number");
    expect_error("[water]\nsigma_a = 1 inf 1\n", GR_EFORMAT,
                 "scene.ini:2: water.sigma_a: 'inf' is not a finite number");
    expect_error("[water]\nior = 1e39\n", GR_ERANGE,
                 "scene.ini:2: water.ior: '1e39' is too large for a float");
    expect_error("[water]\nior = -1e999\n", GR_ERANGE,
                 "scene.ini:2: water.ior: '-1e999' is too large for a float");
    expect_error("[water]\nior = 1.3 1.4\n", GR_EFORMAT,
                 "scene.ini:2: water.ior = 1.3 1.4: expected 1 number, got 2");
    expect_error("[water]\nsigma_a = 1 2\n", GR_EFORMAT,
                 "scene.ini:2: water.sigma_a = 1 2: expected 3 numbers (or 1 for grey), got 2");
    expect_error("[camera]\nposition = 1\n", GR_EFORMAT,
                 "scene.ini:2: camera.position = 1: expected 3 numbers, got 1");
    expect_error("[camera]\nposition = 1, 2, 3, 4\n", GR_EFORMAT,
                 "scene.ini:2: camera.position = 1, 2, 3, 4: expected 3 numbers, got 4");
    expect_error("[water]\nsigma_a = 1,,2,3\n", GR_EFORMAT,
                 "scene.ini:2: water.sigma_a = 1,,2,3: misplaced ','");
    expect_error("[water]\nsigma_a = ,1 2 3\n", GR_EFORMAT,
                 "scene.ini:2: water.sigma_a = ,1 2 3: misplaced ','");
    expect_error("[water]\nsigma_a = 1 2 3,\n", GR_EFORMAT,
                 "scene.ini:2: water.sigma_a = 1 2 3,: misplaced ','");
    /* A '#' glued to a number is not a comment. */
    expect_error("[water]\nsigma_a = 1 2 3#x\n", GR_EFORMAT,
                 "scene.ini:2: water.sigma_a: '3#x' is not a number");
}

static void test_error_integers(void **state)
{
    (void)state;
    expect_error("[image]\nwidth = 32.5\n", GR_EFORMAT,
                 "scene.ini:2: image.width: '32.5' is not an integer");
    expect_error("[image]\nwidth = 1e3\n", GR_EFORMAT,
                 "scene.ini:2: image.width: '1e3' is not an integer");
    expect_error("[image]\nwidth = -\n", GR_EFORMAT,
                 "scene.ini:2: image.width: '-' is not an integer");
    expect_error("[image]\nwidth = 0\n", GR_ERANGE,
                 "scene.ini:2: image.width = 0: out of range [1, 16384]");
    expect_error("[image]\nheight = 16385\n", GR_ERANGE,
                 "scene.ini:2: image.height = 16385: out of range [1, 16384]");
    expect_error("[image]\nwidth = 99999999999999999999999999\n", GR_ERANGE,
                 "scene.ini:2: image.width = 99999999999999999999999999: out of range [1, 16384]");
    expect_error("[image]\nwidth = -99999999999999999999999999\n", GR_ERANGE,
                 "scene.ini:2: image.width = -99999999999999999999999999: out of range [1, "
                 "16384]");
    expect_error("[render]\nfloor_grid = 32\n", GR_EFORMAT,
                 "scene.ini:2: render.floor_grid = 32: expected 2 integers, got 1");
    expect_error("[render]\nvolume_grid = 32 32 1\n", GR_ERANGE,
                 "scene.ini:2: render.volume_grid = 32 32 1: out of range [2, 1024]");
    expect_error("[render]\nseed = 4294967296\n", GR_ERANGE,
                 "scene.ini:2: render.seed = 4294967296: out of range [0, 4294967295]");
    expect_error("[render]\nthreads = 257\n", GR_ERANGE,
                 "scene.ini:2: render.threads = 257: out of range [0, 256]");
    expect_error("[render]\nsh_bands = 9\n", GR_ERANGE,
                 "scene.ini:2: render.sh_bands = 9: out of range [1, 8]");
    expect_error("[render]\nrays = 1048577\n", GR_ERANGE,
                 "scene.ini:2: render.rays = 1048577: out of range [1, 1048576]");
    expect_error("[render]\nsteps = 0\n", GR_ERANGE,
                 "scene.ini:2: render.steps = 0: out of range [1, 4096]");
}

static void test_error_ranges(void **state)
{
    (void)state;
    expect_error("[water]\n\n\n\n\n\nior = 3\n", GR_ERANGE,
                 "scene.ini:7: water.ior = 3: out of range [1, 2]");
    expect_error("[water]\nior = 0.999\n", GR_ERANGE,
                 "scene.ini:2: water.ior = 0.999: out of range [1, 2]");
    expect_error("[water]\ng = 1\n", GR_ERANGE, "scene.ini:2: water.g = 1: out of range (-1, 1)");
    expect_error("[water]\ng = -1\n", GR_ERANGE, "scene.ini:2: water.g = -1: out of range (-1, 1)");
    expect_error("[water]\ndepth = 0\n", GR_ERANGE,
                 "scene.ini:2: water.depth = 0: out of range (0, 10000]");
    expect_error("[water]\nsigma_s = -0.1\n", GR_ERANGE,
                 "scene.ini:2: water.sigma_s = -0.1: out of range [0, 1e+06]");
    expect_error("[cave]\nalbedo = 0.5, -0.1, 0.5\n", GR_ERANGE,
                 "scene.ini:2: cave.albedo = 0.5, -0.1, 0.5: out of range [0, 1]");
    expect_error("[camera]\nvfov = 0\n", GR_ERANGE,
                 "scene.ini:2: camera.vfov = 0: out of range (0, 179]");
    expect_error("[camera]\nvfov = 179.5\n", GR_ERANGE,
                 "scene.ini:2: camera.vfov = 179.5: out of range (0, 179]");
    expect_error("[camera]\nposition = 0 2e6 0\n", GR_ERANGE,
                 "scene.ini:2: camera.position = 0 2e6 0: out of range [-1e+06, 1e+06]");
    expect_error("[camera]\nup = 0 0 0\n", GR_ERANGE,
                 "scene.ini:2: camera.up = 0 0 0: must not be the zero vector");
    expect_error("[image]\nexposure = 65\n", GR_ERANGE,
                 "scene.ini:2: image.exposure = 65: out of range [-64, 64]");
    expect_error("[sun]\nelevation = 91\n", GR_ERANGE,
                 "scene.ini:2: sun.elevation = 91: out of range [-90, 90]");
    expect_error("[sun]\nazimuth = -361\n", GR_ERANGE,
                 "scene.ini:2: sun.azimuth = -361: out of range [-360, 360]");
    expect_error("[sun]\nangular_radius = 5.5\n", GR_ERANGE,
                 "scene.ini:2: sun.angular_radius = 5.5: out of range [0, 5]");
    expect_error("[sun]\ndirection = 0 0 0\n", GR_ERANGE,
                 "scene.ini:2: sun.direction = 0 0 0: must not be the zero vector");
    expect_error("[sky]\nturbidity = 1.5\n", GR_ERANGE,
                 "scene.ini:2: sky.turbidity = 1.5: out of range [1.7, 10]");
    expect_error("[sky]\nintensity = -1\n", GR_ERANGE,
                 "scene.ini:2: sky.intensity = -1: out of range [0, 1e+09]");
}

static void test_error_enums_and_paths(void **state)
{
    char *text = NULL;
    size_t n = 0;
    (void)state;
    expect_error("[sky]\nmodel = foo\n", GR_EFORMAT,
                 "scene.ini:2: sky.model: unknown value 'foo' (known: analytic, constant, envmap)");
    expect_error("[sky]\nmodel = analytic constant\n", GR_EFORMAT,
                 "scene.ini:2: sky.model: unknown value 'analytic constant' (known: analytic, "
                 "constant, envmap)");
    expect_error("[waves]\nmodel = ocean\n", GR_EFORMAT,
                 "scene.ini:2: waves.model: unknown value 'ocean' (known: flat, gerstner, "
                 "spectrum)");
    expect_error("[waves]\nspectrum = pm\n", GR_EFORMAT,
                 "scene.ini:2: waves.spectrum: unknown value 'pm' (known: phillips, jonswap)");
    expect_error("[render]\nmethod = path\n", GR_EFORMAT,
                 "scene.ini:2: render.method: unknown value 'path' (known: fast, reference, first_light)");
    expect_error("[cave]\nmesh = \"abc\n", GR_EFORMAT,
                 "scene.ini:2: cave.mesh: missing closing '\"'");
    expect_error("[cave]\nmesh = \"abc\" x\n", GR_EFORMAT,
                 "scene.ini:2: cave.mesh: text after the closing '\"'");
    expect_error("[cave]\nmesh = a\"b\n", GR_EFORMAT,
                 "scene.ini:2: cave.mesh: '\"' inside a value (paths cannot contain '\"')");
    expect_error("[cave]\nmesh = \"\"\n", GR_EFORMAT,
                 "scene.ini:2: cave.mesh: empty path (use builtin or none)");
    /* A path of 512 bytes does not fit GR_PATH_MAX with its NUL. */
    text = (char *)malloc(64 + GR_PATH_MAX);
    assert_non_null(text);
    n = (size_t)sprintf(text, "[sky]\nenvmap = ");
    memset(text + n, 'a', GR_PATH_MAX);
    strcpy(text + n + GR_PATH_MAX, "\n");
    expect_error(text, GR_ERANGE, "scene.ini:2: sky.envmap: path longer than 511 bytes");
    /* ... and 511 bytes do. */
    strcpy(text + n + GR_PATH_MAX - 1, "\n");
    {
        gr_scene s;
        gr_error err;
        assert_int_equal(parse_str(text, &s, &err), GR_OK);
        assert_int_equal(strlen(s.sky.envmap), GR_PATH_MAX - 1);
    }
    free(text);
}

/* The [waves] keys of issue 5: the Gerstner tuples, the power-of-two
 * resolution, the calm box. */
/* image.exposure: auto (the default) or a number of stops; image.tone:
 * clamp (the default) or filmic. */
static void test_image_keys(void **state)
{
    gr_scene s;
    gr_error err;
    (void)state;
    gr_scene_default(&s);
    assert_int_equal(s.image.exposure_auto, 1);
    assert_true(s.image.exposure == 0.0f);
    assert_int_equal(s.image.tone, GR_TONE_CLAMP);
    assert_int_equal(parse_str("[image]\nexposure = 2.5\ntone = filmic\n", &s, &err), GR_OK);
    assert_int_equal(s.image.exposure_auto, 0);
    assert_true(s.image.exposure == 2.5f);
    assert_int_equal(s.image.tone, GR_TONE_FILMIC);
    assert_round_trip(&s);
    /* auto after a number: the number is reset, so the struct is the
     * default's again, and a number after auto switches auto off. */
    set_ok(&s, "image.exposure=auto");
    set_ok(&s, "image.tone=clamp");
    {
        gr_scene def;
        gr_scene_default(&def);
        assert_scene_same(&s, &def);
    }
    assert_round_trip(&s);
    set_ok(&s, "image.exposure=-64");
    assert_int_equal(s.image.exposure_auto, 0);
    assert_true(s.image.exposure == -64.0f);
    assert_round_trip(&s);
    assert_int_equal(parse_str("[image]\nexposure = auto\n", &s, &err), GR_OK);
    assert_int_equal(s.image.exposure_auto, 1);
    /* What is not auto or a number says both; a number out of range or
     * too large says so. */
    expect_error("[image]\nexposure = bright\n", GR_EFORMAT,
                 "scene.ini:2: image.exposure: 'bright' is not auto or a number of stops in "
                 "[-64, 64]");
    expect_error("[image]\nexposure = Auto\n", GR_EFORMAT,
                 "scene.ini:2: image.exposure: 'Auto' is not auto or a number of stops in "
                 "[-64, 64]");
    expect_error("[image]\nexposure = 1 2\n", GR_EFORMAT,
                 "scene.ini:2: image.exposure: '1 2' is not auto or a number of stops in "
                 "[-64, 64]");
    expect_error("[image]\nexposure = nan\n", GR_EFORMAT,
                 "scene.ini:2: image.exposure: 'nan' is not auto or a number of stops in "
                 "[-64, 64]");
    expect_error("[image]\nexposure = -64.5\n", GR_ERANGE,
                 "scene.ini:2: image.exposure = -64.5: out of range [-64, 64]");
    expect_error("[image]\nexposure = 1e39\n", GR_ERANGE,
                 "scene.ini:2: image.exposure: '1e39' is too large for a float");
    expect_error("[image]\ntone = reinhard\n", GR_EFORMAT,
                 "scene.ini:2: image.tone: unknown value 'reinhard' (known: clamp, filmic)");
    expect_error("[image]\nexposure = auto\nexposure = 1\n", GR_EFORMAT,
                 "scene.ini:3: duplicate key image.exposure (first given on line 2)");
    expect_set_error("image.exposure=bright", GR_EFORMAT,
                     "--set image.exposure=bright: 'bright' is not auto or a number of stops in "
                     "[-64, 64]");
    expect_set_error("image.tone=x", GR_EFORMAT,
                     "--set image.tone=x: unknown value 'x' (known: clamp, filmic)");
    expect_error("[image]\nwhite = 1\n", GR_EFORMAT,
                 "scene.ini:2: unknown key 'white' in [image] (known: width, height, exposure, "
                 "tone)");
}

static void test_waves_keys(void **state)
{
    gr_scene s;
    gr_error err;
    (void)state;
    assert_int_equal(parse_str("[waves]\nmodel = gerstner\ngerstner = 90 10 0.5 1 -45\n"
                                      "calm_box = -1 -2 3 4\nresolution = 1024\ngrid = 2\n",
                                      &s, &err),
                     GR_OK);
    assert_int_equal(s.waves.model, GR_WAVES_GERSTNER);
    assert_int_equal(s.waves.n_gerstner, 1);
    assert_true(s.waves.gerstner[0].direction == 90.0f && s.waves.gerstner[0].wavelength == 10.0f &&
                s.waves.gerstner[0].amplitude == 0.5f && s.waves.gerstner[0].steepness == 1.0f &&
                s.waves.gerstner[0].phase == -45.0f);
    /* the slots past n_gerstner are cleared, so scenes compare with memcmp */
    assert_true(s.waves.gerstner[1].wavelength == 0.0f && s.waves.gerstner[2].amplitude == 0.0f);
    assert_true(s.waves.calm_box[0] == -1.0f && s.waves.calm_box[3] == 4.0f);
    assert_int_equal(s.waves.resolution, 1024);
    assert_int_equal(s.waves.grid, 2);
    assert_round_trip(&s);
    assert_int_equal(parse_str("[waves]\ngerstner = none\nspectrum = phillips\n"
                                      "model = spectrum\n",
                                      &s, &err),
                     GR_OK);
    assert_int_equal(s.waves.n_gerstner, 0);
    assert_int_equal(s.waves.spectrum, GR_SPECTRUM_PHILLIPS);
    assert_round_trip(&s);
    set_ok(&s, "waves.gerstner=1 2 3 0.5 4;5 6 7 0 8 ; -1,1e-3,0,0,360;0 1 0 0 0;0 1 0 0 0;"
               "0 1 0 0 0;0 1 0 0 0;0 1 0 0 1");
    assert_int_equal(s.waves.n_gerstner, 8);
    assert_true(s.waves.gerstner[2].wavelength == 1e-3f && s.waves.gerstner[7].phase == 1.0f);
    assert_round_trip(&s);
    expect_error("[waves]\ngerstner = 0 1 0 0 0;0 1 0 0 0;0 1 0 0 0;0 1 0 0 0;0 1 0 0 0;"
                 "0 1 0 0 0;0 1 0 0 0;0 1 0 0 0;0 1 0 0 0\n",
                 GR_ERANGE,
                 "scene.ini:2: waves.gerstner = 0 1 0 0 0;0 1 0 0 0;0 1 0 0 0;0 1 0 0 0;0 1 0 0 "
                 "0;0 1 0 0 0;0 1 0 0 0;0 1 0 0 0;0 1 0 0 0: more than 8 components");
    expect_error("[waves]\ngerstner = 0 1 0 0\n", GR_EFORMAT,
                 "scene.ini:2: waves.gerstner = 0 1 0 0: component 1: expected 5 numbers "
                 "(direction wavelength amplitude steepness phase), got 4");
    expect_error("[waves]\ngerstner = 0 1 0 0 0;\n", GR_EFORMAT,
                 "scene.ini:2: waves.gerstner = 0 1 0 0 0;: empty component (before or after a "
                 "';')");
    expect_error("[waves]\ngerstner = 0 1 0 0 0; 0 0 1 0.5 0\n", GR_ERANGE,
                 "scene.ini:2: waves.gerstner = 0 1 0 0 0; 0 0 1 0.5 0: component 2: "
                 "wavelength out of range (0, 10000]");
    expect_error("[waves]\ngerstner = 0 1 0 1.5 0\n", GR_ERANGE,
                 "scene.ini:2: waves.gerstner = 0 1 0 1.5 0: component 1: steepness out of "
                 "range [0, 1]");
    expect_error("[waves]\nresolution = 96\n", GR_ERANGE,
                 "scene.ini:2: waves.resolution = 96: not a power of two");
    expect_error("[waves]\nresolution = 2048\n", GR_ERANGE,
                 "scene.ini:2: waves.resolution = 2048: out of range [4, 1024]");
    expect_error("[waves]\ncalm_box = 1 0 0 1\n", GR_ERANGE,
                 "scene.ini:2: waves.calm_box = 1 0 0 1: expected xmin zmin xmax zmax with min "
                 "<= max");
    expect_error("[waves]\ncalm_box = 0 0 1\n", GR_EFORMAT,
                 "scene.ini:2: waves.calm_box = 0 0 1: expected 4 numbers, got 3");
    expect_error("[waves]\nwind_speed = 0\n", GR_ERANGE,
                 "scene.ini:2: waves.wind_speed = 0: out of range (0, 50]");
    expect_error("[waves]\ncalm = 1.5\n", GR_ERANGE,
                 "scene.ini:2: waves.calm = 1.5: out of range [0, 1]");
}

static void test_error_sun_forms(void **state)
{
    (void)state;
    expect_error("[sun]\ndirection = 0 1 0\nelevation = 30\n", GR_EFORMAT,
                 "scene.ini:3: sun.elevation: sun.direction was given on line 2; give either "
                 "direction or elevation/azimuth, not both");
    expect_error("[sun]\nazimuth = 10\n\ndirection = 0 1 0\n", GR_EFORMAT,
                 "scene.ini:4: sun.direction: sun.azimuth was given on line 2; give either "
                 "direction or elevation/azimuth, not both");
}

static void test_error_bytes(void **state)
{
    static char text[8192];
    size_t n = 0;
    (void)state;
    /* An embedded NUL (the length says the text goes on). */
    expect_error_len("[water]\nior = 1\0.3\n", 19, GR_EFORMAT, "scene.ini:2: NUL byte in the text");
    /* A line of 4097 bytes is rejected, 4096 accepted (line ending not
     * counted, CRLF included). */
    n = (size_t)sprintf(text, "[water]\n\n#");
    memset(text + n, 'x', 4096);
    strcpy(text + n + 4096, "\r\nior = 1.3\n");
    expect_error(text, GR_EFORMAT, "scene.ini:3: line longer than 4096 bytes");
    strcpy(text + n + 4095, "\r\nior = 1.3\n");
    {
        gr_scene s;
        gr_error err;
        assert_int_equal(parse_str(text, &s, &err), GR_OK);
        assert_true(s.water.ior == 1.3f);
    }
}

static void test_error_null_err(void **state)
{
    gr_scene s;
    (void)state;
    gr_scene_default(&s);
    assert_int_equal(gr_scene_parse("[x]\n", 4, "a", &s, NULL), GR_EFORMAT);
    assert_int_equal(gr_scene_set(&s, "water.ior=9", NULL), GR_ERANGE);
    assert_int_equal(gr_scene_parse(NULL, 0, NULL, &s, NULL), GR_OK);
    assert_int_equal(gr_scene_parse("", 0, "x", NULL, NULL), GR_EINVAL);
    assert_int_equal(gr_scene_load("demos/definitely-missing.ini", &s, NULL), GR_EIO);
}

/* ---- values ----------------------------------------------------------------- */

static void test_values_accepted(void **state)
{
    gr_scene s;
    gr_error err;
    (void)state;
    assert_int_equal(parse_str("[water]\n"
                               "ior = 1.5\n"
                               "sigma_a = 1,2,3\n"
                               "sigma_s = 0.1 , 0.2 ,0.3\n"
                               "floor_albedo = 0.25\n"
                               "g = -0.5\n"
                               "depth = 1e1\n"
                               "[sun]\n"
                               "radiance = +7\n"
                               "[camera]\n"
                               "position = -.5\t2.\t3\n"
                               "[render]\n"
                               "seed = 4294967295\n"
                               "threads = +4\n"
                               "volume_grid = 8, 9, 10\n",
                               &s, &err),
                     GR_OK);
    assert_true(s.water.ior == 1.5f);
    assert_vec(s.water.sigma_a, 1.0f, 2.0f, 3.0f);
    assert_vec(s.water.sigma_s, 0.1f, 0.2f, 0.3f);
    assert_vec(s.water.floor_albedo, 0.25f, 0.25f, 0.25f); /* grey */
    assert_vec(s.sun.radiance, 7.0f, 7.0f, 7.0f);
    assert_true(s.water.g == -0.5f);
    assert_true(s.water.depth == 10.0f);
    assert_vec(s.camera.position, -0.5f, 2.0f, 3.0f);
    assert_true(s.render.seed == 4294967295u);
    assert_int_equal(s.render.threads, 4);
    assert_int_equal(s.render.volume_grid[0], 8);
    assert_int_equal(s.render.volume_grid[1], 9);
    assert_int_equal(s.render.volume_grid[2], 10);
    /* Keys not given keep their values. */
    assert_true(s.camera.vfov == 65.0f);
    assert_int_equal(err.code, GR_OK);
}

static void test_values_bounds_inclusive(void **state)
{
    gr_scene s;
    gr_error err;
    (void)state;
    assert_int_equal(parse_str("[water]\nior = 1\ndepth = 10000\nfloor_albedo = 1 0 1\n"
                               "[camera]\nvfov = 179\n[image]\nwidth = 16384\nheight = 1\n"
                               "[render]\nthreads = 256\nseed = 0\nsh_bands = 8\n"
                               "[sky]\nturbidity = 1.7\n[sun]\nelevation = -90\nazimuth = 360\n",
                               &s, &err),
                     GR_OK);
    assert_int_equal(s.image.width, 16384);
    /* A tiny value underflows to the nearest float instead of failing. */
    assert_int_equal(parse_str("[water]\nsigma_a = 1e-50\n", &s, &err), GR_OK);
    assert_true(s.water.sigma_a.x == 0.0f);
}

static void test_values_comments(void **state)
{
    gr_scene s;
    gr_error err;
    (void)state;
    assert_int_equal(parse_str("# whole line\n"
                               "   # indented\n"
                               "[water]   # after a section\n"
                               "ior = 1.25 # after a value\n"
                               "depth = 7\t# after a tab\n"
                               "[cave]\n"
                               "mesh = caves/a#1.obj  # '#' glued to text is part of the path\n",
                               &s, &err),
                     GR_OK);
    assert_true(s.water.ior == 1.25f);
    assert_true(s.water.depth == 7.0f);
    assert_string_equal(s.cave.obj, "caves/a#1.obj");
    assert_int_equal(s.cave.builtin, 0);
    assert_int_equal(s.cave.none, 0);
    assert_int_equal(s.cave.obj_line, 7);

    assert_int_equal(parse_str("[cave]\nmesh = my cave #1.obj\n", &s, &err), GR_OK);
    assert_string_equal(s.cave.obj, "my cave");
    assert_int_equal(parse_str("[cave]\nmesh = \"my cave #1.obj\"  # quoted\n", &s, &err), GR_OK);
    assert_string_equal(s.cave.obj, "my cave #1.obj");
}

static void test_values_crlf(void **state)
{
    gr_scene s;
    gr_error err;
    (void)state;
    assert_int_equal(parse_str("\xEF\xBB\xBF# BOM and CRLF\r\n[water]\r\nior = 1.25\r\n\r\n"
                               "[cave]\r\nmesh = a.obj\r\n[sky]\r\nenvmap = \"s.hdr\"\r\n"
                               "model = envmap", /* no final line ending */
                               &s, &err),
                     GR_OK);
    assert_true(s.water.ior == 1.25f);
    assert_string_equal(s.cave.obj, "a.obj");
    assert_int_equal(s.cave.obj_line, 6);
    assert_string_equal(s.sky.envmap, "s.hdr");
    assert_int_equal(s.sky.envmap_line, 8);
    assert_int_equal(s.sky.kind, GR_SKY_ENVMAP);
    expect_error("[water]\r\nior = x\r\n", GR_EFORMAT, "scene.ini:2: water.ior: 'x' is not a number");
}

static void test_values_quotes_and_mesh(void **state)
{
    gr_scene s;
    gr_error err;
    (void)state;
    assert_int_equal(parse_str("[cave]\nmesh = \"  spaced name.obj \"\n", &s, &err), GR_OK);
    assert_string_equal(s.cave.obj, "  spaced name.obj ");
    /* Quoted keywords are file names. */
    assert_int_equal(parse_str("[cave]\nmesh = \"builtin\"\n", &s, &err), GR_OK);
    assert_int_equal(s.cave.builtin, 0);
    assert_string_equal(s.cave.obj, "builtin");
    assert_int_equal(parse_str("[cave]\nmesh = none\n", &s, &err), GR_OK);
    assert_int_equal(s.cave.none, 1);
    assert_int_equal(s.cave.builtin, 0);
    assert_int_equal(parse_str("[cave]\nmesh = x.obj\n[cave]\n", &s, &err), GR_OK);
    assert_int_equal(parse_str("[cave]\nmesh = none\n", &s, &err), GR_OK);
    set_ok(&s, "cave.mesh=builtin");
    assert_int_equal(s.cave.builtin, 1);
    assert_int_equal(s.cave.none, 0);
    assert_int_equal(s.cave.obj_line, -1);
    /* An empty envmap path is allowed (it is the default). */
    assert_int_equal(parse_str("[sky]\nenvmap = \"\"\n", &s, &err), GR_OK);
    assert_string_equal(s.sky.envmap, "");
    /* Sections and keys are whitespace-tolerant. */
    assert_int_equal(parse_str("\t[ water ]\t\n\tior\t=\t1.5\t\n", &s, &err), GR_OK);
    assert_true(s.water.ior == 1.5f);
}

static void test_values_sun_forms(void **state)
{
    gr_scene s;
    gr_error err;
    gr_vec3 d;
    (void)state;
    /* Direction form: normalised, angles derived. */
    assert_int_equal(parse_str("[sun]\ndirection = 0, 2, 0\n", &s, &err), GR_OK);
    assert_int_equal(s.sun.from_angles, 0);
    assert_vec(s.sun.direction, 0.0f, 1.0f, 0.0f);
    assert_true(fabsf(s.sun.elevation - 90.0f) < 1e-3f);

    /* Angle form, one angle only: the other keeps the default. */
    assert_int_equal(parse_str("[sun]\nelevation = 30\n", &s, &err), GR_OK);
    assert_int_equal(s.sun.from_angles, 1);
    assert_true(s.sun.azimuth == 180.0f);
    d = gr_sun_direction_from_angles(30.0f, 180.0f);
    assert_memory_equal(&s.sun.direction, &d, sizeof d);

    /* A later --set of either form switches. */
    set_ok(&s, "sun.direction=1 0 0");
    assert_int_equal(s.sun.from_angles, 0);
    assert_vec(s.sun.direction, 1.0f, 0.0f, 0.0f);
    assert_true(fabsf(s.sun.azimuth - 90.0f) < 1e-3f);
    assert_true(fabsf(s.sun.elevation) < 1e-3f);
    set_ok(&s, "sun.elevation=30");
    assert_int_equal(s.sun.from_angles, 1);
    assert_true(s.sun.elevation == 30.0f);
    /* The azimuth came from the direction: the sun is still over +x. */
    assert_true(fabsf(s.sun.direction.x - 0.8660254f) < 1e-5f);
    assert_true(fabsf(s.sun.direction.y - 0.5f) < 1e-5f);
    assert_true(fabsf(s.sun.direction.z) < 1e-5f);

    /* A file may give the two angles in either order. */
    assert_int_equal(parse_str("[sun]\nazimuth = 90\nelevation = 0\n", &s, &err), GR_OK);
    d = gr_sun_direction_from_angles(0.0f, 90.0f);
    assert_memory_equal(&s.sun.direction, &d, sizeof d);
}

/* ---- --set -------------------------------------------------------------------- */

static void test_set(void **state)
{
    gr_scene s;
    (void)state;
    gr_scene_default(&s);
    set_ok(&s, "water.ior=1.5");
    assert_true(s.water.ior == 1.5f);
    set_ok(&s, "  water.depth = 5  ");
    assert_true(s.water.depth == 5.0f);
    set_ok(&s, "sun.radiance=3");
    assert_vec(s.sun.radiance, 3.0f, 3.0f, 3.0f);
    set_ok(&s, "render.floor_grid=16,8");
    assert_int_equal(s.render.floor_grid[0], 16);
    assert_int_equal(s.render.floor_grid[1], 8);
    set_ok(&s, "sky.model=constant");
    assert_int_equal(s.sky.kind, GR_SKY_CONSTANT);
    /* No comment processing in overrides: the shell already split words. */
    set_ok(&s, "cave.mesh=caves/a #1.obj");
    assert_string_equal(s.cave.obj, "caves/a #1.obj");
    assert_int_equal(s.cave.obj_line, -1);
    set_ok(&s, "sky.envmap=\"sky maps/x.hdr\"");
    assert_string_equal(s.sky.envmap, "sky maps/x.hdr");
    assert_int_equal(s.sky.envmap_line, -1);
    /* Overrides after a file may repeat a key. */
    set_ok(&s, "water.ior=1.25");
    assert_true(s.water.ior == 1.25f);
    set_ok(&s, "image.width=1 ");
    assert_int_equal(s.image.width, 1);
}

static void test_set_errors(void **state)
{
    (void)state;
    expect_set_error("water.ior=abc", GR_EFORMAT, "--set water.ior=abc: 'abc' is not a number");
    expect_set_error("water.ior=3", GR_ERANGE, "--set water.ior=3: out of range [1, 2]");
    expect_set_error("water.ior=1 2", GR_EFORMAT, "--set water.ior=1 2: expected 1 number, got 2");
    expect_set_error("water.ior=", GR_EFORMAT, "--set water.ior=: missing value");
    expect_set_error("water.ior", GR_EFORMAT, "--set water.ior: expected section.key=value");
    expect_set_error("ior=1.3", GR_EFORMAT, "--set ior=1.3: expected section.key=value");
    expect_set_error("watr.ior=1", GR_EFORMAT,
                     "--set watr.ior=1: unknown section [watr] (known: camera, image, sun, sky, "
                     "water, waves, cave, render)");
    expect_set_error("water.iorr=1", GR_EFORMAT,
                     "--set water.iorr=1: unknown key 'iorr' in [water] (known: type, ior, sigma_a, "
                     "sigma_s, g, depth, floor_albedo)");
    expect_set_error("sky.model=sunny", GR_EFORMAT,
                     "--set sky.model=sunny: unknown value 'sunny' (known: analytic, constant, "
                     "envmap)");
    expect_set_error("image.width=0", GR_ERANGE, "--set image.width=0: out of range [1, 16384]");
    expect_set_error("camera.up=0,0,0", GR_ERANGE, "--set camera.up=0,0,0: must not be the zero vector");
    expect_set_error("cave.mesh=a\nb", GR_EFORMAT, "--set cave.mesh=a\nb: contains a line break");
}

/* ---- round trip ------------------------------------------------------------------ */

static void test_round_trip_default(void **state)
{
    gr_scene s;
    static char buf[16384];
    size_t n = 0, m = 0;
    (void)state;
    gr_scene_default(&s);
    assert_round_trip(&s);
    /* The length is known without a buffer, and a short buffer gets a
     * truncated, NUL-terminated prefix. */
    n = gr_scene_format(&s, NULL, 0);
    m = gr_scene_format(&s, buf, sizeof buf);
    assert_int_equal(n, m);
    assert_int_equal(gr_scene_format(&s, buf, 10), n);
    assert_int_equal(strlen(buf), 9);
    /* The defaults print in their short forms. */
    m = gr_scene_format(&s, buf, sizeof buf);
    assert_non_null(strstr(buf, "\nsigma_a = 0.2278 0.0623 0.0235\n"));
    assert_non_null(strstr(buf, "\nazimuth = 180\n"));
    assert_non_null(strstr(buf, "\nmesh = builtin\n"));
    assert_non_null(strstr(buf, "\nenvmap = \"\"\n"));
}

static void test_round_trip_changed(void **state)
{
    gr_scene s;
    (void)state;
    gr_scene_default(&s);
    set_ok(&s, "camera.position=0.1 -1e-7 123456.7");
    set_ok(&s, "camera.up=0.3 1 0.2");
    set_ok(&s, "camera.vfov=33.333333");
    set_ok(&s, "image.exposure=-1.5");
    set_ok(&s, "sun.direction=0.3 0.5 -0.8");
    set_ok(&s, "sun.angular_radius=0");
    set_ok(&s, "sky.model=envmap");
    set_ok(&s, "sky.envmap=maps/a b#c.hdr");
    set_ok(&s, "water.sigma_a=0.1 0.2 0.30000001");
    set_ok(&s, "water.g=-0.999");
    set_ok(&s, "cave.mesh=\"dir with space/cave.obj\"");
    set_ok(&s, "render.seed=4000000000");
    set_ok(&s, "render.volume_grid=2 3 1024");
    assert_round_trip(&s);
    set_ok(&s, "cave.mesh=none");
    set_ok(&s, "sky.model=constant");
    set_ok(&s, "sun.azimuth=-359.99");
    assert_round_trip(&s);
}

/* Random floats of every magnitude, and random unit directions. */
static void test_round_trip_random(void **state)
{
    gr_scene s;
    char a[128];
    uint64_t h = 12345;
    int i = 0, j = 0;
    (void)state;
    for (i = 0; i < 3000; i++) {
        float v[12];
        gr_vec3 d;
        for (j = 0; j < 12; j++) {
            double mant = 0.0;
            int e = 0;
            h = h * 6364136223846793005ULL + 1442695040888963407ULL;
            mant = (double)(h >> 11) / 9007199254740992.0; /* [0, 1) */
            e = (int)((h >> 3) % 14) - 9;                  /* 1e-9 .. 1e4 */
            v[j] = (float)(mant * pow(10.0, e));
        }
        gr_scene_default(&s);
        s.camera.position = gr_v3(v[0], -v[1], v[2]);
        s.camera.look_at = gr_v3(v[3], v[4], -v[5]);
        s.water.sigma_a = gr_v3(v[6], v[7], v[8]);
        s.sun.radiance = gr_v3(v[9], v[10], v[11]);
        s.water.ior = 1.0f + (v[0] - (float)floor((double)v[0]));
        s.camera.vfov = 1.0f + (float)fmod((double)v[1] * 1e6, 170.0);
        s.sun.elevation = -90.0f + (float)fmod((double)v[2] * 1e3, 180.0);
        s.sun.azimuth = (float)fmod((double)v[3] * 1e3, 360.0);
        s.sun.direction = gr_sun_direction_from_angles(s.sun.elevation, s.sun.azimuth);
        assert_round_trip(&s);
        /* A direction through --set (normalised there), printed and read
         * back: it must stay exactly the same. */
        d = gr_v3(v[4] - 0.5f, v[7] + 0.01f, -v[10]);
        snprintf(a, sizeof a, "sun.direction=%.9g %.9g %.9g", (double)d.x, (double)d.y,
                 (double)d.z);
        set_ok(&s, a);
        assert_round_trip(&s);
    }
}

/* ---- files and paths ---------------------------------------------------------------- */

static void test_demo_blue_grotto(void **state)
{
    gr_scene s, def, a;
    gr_error err;
    (void)state;
    if (gr_scene_load("demos/blue-grotto.ini", &s, &err) != GR_OK) {
        fail_msg("%s", err.msg);
    }
    gr_scene_default(&def);
    assert_scene_same(&s, &def);
    assert_string_equal(s.base_dir, "demos/");
    assert_string_equal(s.source, "demos/blue-grotto.ini");
    assert_true(s.cave.obj_line > 0);
    /* Bit for bit, bookkeeping aside. */
    a = s;
    memcpy(a.source, def.source, sizeof a.source);
    memcpy(a.base_dir, def.base_dir, sizeof a.base_dir);
    a.cave.obj_line = def.cave.obj_line;
    a.sky.envmap_line = def.sky.envmap_line;
    assert_memory_equal(&a, &def, sizeof a);
}

static void test_demo_others(void **state)
{
    gr_scene s;
    gr_error err;
    (void)state;
    if (gr_scene_load("demos/paper.ini", &s, &err) != GR_OK) {
        fail_msg("%s", err.msg);
    }
    assert_true(s.water.depth == 5.0f);
    assert_true(s.sun.angular_radius == 0.0f);
    assert_int_equal(s.image.width, 640);
    assert_int_equal(s.image.height, 480);
    assert_int_equal(s.cave.builtin, 1);
    assert_int_equal(s.render.floor_grid[0] * s.render.floor_grid[1], 32 * 32);
    assert_int_equal(s.render.volume_grid[0] * s.render.volume_grid[1] * s.render.volume_grid[2],
                     32 * 32 * 8);
    assert_int_equal(s.render.rays, 3072);
    assert_int_equal(s.render.sh_bands * s.render.sh_bands, 16);
    assert_int_equal(s.render.steps, 32);
    assert_int_equal(gr_scene_validate(&s, &err), GR_OK);

    if (gr_scene_load("demos/open-sea.ini", &s, &err) != GR_OK) {
        fail_msg("%s", err.msg);
    }
    assert_int_equal(s.cave.none, 1);
    assert_int_equal(s.cave.builtin, 0);
    assert_true(s.camera.position.y > 0.0f);
    assert_int_equal(gr_scene_validate(&s, &err), GR_OK);
}

static void test_load_and_resolve(void **state)
{
    char dir[] = "/tmp/grotto-scene-XXXXXX";
    char path[128], want[512], out[GR_PATH_MAX];
    const char *text = NULL;
    gr_scene s, before;
    gr_error err;
    (void)state;
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/a.ini", dir);
    text = "# test\n[sky]\nmodel = envmap\nenvmap = maps/sky.pfm\n[cave]\nmesh = c.obj\n";
    gr_test_write_file(path, text, strlen(text));
    if (gr_scene_load(path, &s, &err) != GR_OK) {
        fail_msg("%s", err.msg);
    }
    snprintf(want, sizeof want, "%s/", dir);
    assert_string_equal(s.base_dir, want);
    assert_string_equal(s.source, path);
    assert_int_equal(s.sky.envmap_line, 4);
    assert_int_equal(s.cave.obj_line, 6);
    assert_int_equal(gr_scene_resolve_path(&s, s.cave.obj, out, sizeof out, &err), GR_OK);
    snprintf(want, sizeof want, "%s/c.obj", dir);
    assert_string_equal(out, want);
    assert_int_equal(gr_scene_resolve_path(&s, "/abs/x.obj", out, sizeof out, &err), GR_OK);
    assert_string_equal(out, "/abs/x.obj");
    assert_int_equal(gr_scene_resolve_path(&s, s.cave.obj, out, 8, &err), GR_ERANGE);
    assert_int_equal(gr_scene_resolve_path(&s, "", out, sizeof out, &err), GR_EINVAL);

    /* A parse error names the file and line; the scene is untouched. */
    text = "[water]\nior = 1.3\ng = 2\n";
    gr_test_write_file(path, text, strlen(text));
    gr_scene_default(&s);
    set_ok(&s, "water.depth=3");
    before = s;
    assert_int_equal(gr_scene_load(path, &s, &err), GR_ERANGE);
    snprintf(want, sizeof want, "%s:3: water.g = 2: out of range (-1, 1)", path);
    assert_string_equal(err.msg, want);
    assert_memory_equal(&s, &before, sizeof s);
    remove(path);
    rmdir(dir);

    /* A missing file. */
    assert_int_equal(gr_scene_load("demos/definitely-missing.ini", &s, &err), GR_EIO);
    assert_true(strncmp(err.msg, "demos/definitely-missing.ini: cannot open", 41) == 0);

    /* No directory: base_dir "" and paths stay relative to the cwd. */
    gr_scene_default(&s);
    assert_string_equal(s.base_dir, "");
    assert_int_equal(gr_scene_resolve_path(&s, "x.obj", out, sizeof out, &err), GR_OK);
    assert_string_equal(out, "x.obj");
}

/* A second parse under another name forgets line numbers of the first. */
static void test_source_bookkeeping(void **state)
{
    gr_scene s;
    gr_error err;
    (void)state;
    gr_scene_default(&s);
    assert_string_equal(s.source, "");
    assert_int_equal(s.cave.obj_line, 0);
    assert_int_equal(gr_scene_parse("\n[cave]\nmesh = a.obj\n", 20, "one.ini", &s, &err), GR_OK);
    assert_string_equal(s.source, "one.ini");
    assert_int_equal(s.cave.obj_line, 3);
    assert_int_equal(gr_scene_parse("[water]\nior = 1.3\n", 18, "two.ini", &s, &err), GR_OK);
    assert_string_equal(s.source, "two.ini");
    assert_int_equal(s.cave.obj_line, 0);
    assert_string_equal(s.cave.obj, "a.obj");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_error_sections),
        cmocka_unit_test(test_error_keys),
        cmocka_unit_test(test_error_numbers),
        cmocka_unit_test(test_error_integers),
        cmocka_unit_test(test_error_ranges),
        cmocka_unit_test(test_error_enums_and_paths),
        cmocka_unit_test(test_image_keys),
        cmocka_unit_test(test_waves_keys),
        cmocka_unit_test(test_error_sun_forms),
        cmocka_unit_test(test_error_bytes),
        cmocka_unit_test(test_error_null_err),
        cmocka_unit_test(test_values_accepted),
        cmocka_unit_test(test_values_bounds_inclusive),
        cmocka_unit_test(test_values_comments),
        cmocka_unit_test(test_values_crlf),
        cmocka_unit_test(test_values_quotes_and_mesh),
        cmocka_unit_test(test_values_sun_forms),
        cmocka_unit_test(test_set),
        cmocka_unit_test(test_set_errors),
        cmocka_unit_test(test_round_trip_default),
        cmocka_unit_test(test_round_trip_changed),
        cmocka_unit_test(test_round_trip_random),
        cmocka_unit_test(test_demo_blue_grotto),
        cmocka_unit_test(test_demo_others),
        cmocka_unit_test(test_load_and_resolve),
        cmocka_unit_test(test_source_bookkeeping),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
