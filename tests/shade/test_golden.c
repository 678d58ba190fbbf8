/*
 * test_golden.c - bit-exact golden images of small renders.
 *
 * Each case renders a scene at 96x72 through the library (the same path as
 * `grotto render`), encodes it as PPM (8-bit, tone mapped) and compares the
 * bytes with tests/golden/float/<name>.ppm. On a mismatch it writes
 * build/golden/<name>_actual.ppm and <name>_diff.ppm (changed pixels in
 * red over a dimmed copy of the expected image), says how many pixels
 * differ, and names `make golden`, which regenerates the files
 * (GR_GOLDEN_UPDATE=1). A changed golden image needs a commit message that
 * says why.
 *
 * Also checked: rendering the rows in another order (as threads would)
 * gives the same bits, and the linear PFM output is deterministic.
 */
#define _POSIX_C_SOURCE 200809L /* mkdir */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "grotto/io.h"
#include "grotto/shade.h"
#include "gr_test.h"

#define GOLDEN_DIR "tests/golden/float"
#define OUT_DIR "build/golden"
#define W 96
#define H 72

typedef gr_test_world world;

/* The scene at scene_path (NULL: the default) at W x H. */
static void load(world *w, const char *scene_path)
{
    gr_error err;
    memset(w, 0, sizeof *w);
    if (scene_path != NULL) {
        assert_int_equal(gr_scene_load(scene_path, &w->scene, &err), GR_OK);
    } else {
        gr_scene_default(&w->scene);
    }
    /* the walls' stand-in for the glow the images were made with */
    w->scene.cave.ambient = gr_v3(0.04f, 0.09f, 0.15f);
    w->scene.image.width = W;
    w->scene.image.height = H;
    gr_test_world_build(w);
}

static void unload(world *w) { gr_test_world_free(w); }

/* Renders rows in the order given by reverse (0 forward, 1 backward),
 * through the BVH (the product's path) or, with oracle, the exhaustive
 * loops. */
static void render(world *w, gr_image *img, int reverse, int oracle)
{
    gr_shader fl;
    gr_error err;
    int y = 0;
    img->width = W;
    img->height = H;
    img->rgb = malloc(sizeof(float) * 3 * W * H);
    assert_non_null(img->rgb);
    assert_int_equal(gr_shader_init(&fl, &w->scene, &w->mesh, oracle ? NULL : w->bvh, &w->sky, W, H,
                                w->normals, w->skyvis, &err),
                     GR_OK);
    if (reverse) {
        uint32_t v = w->mesh.n_verts;
        while (v > 0) {
            v--;
            gr_shader_prepare_range(&fl, v, v + 1);
        }
        for (y = H - 1; y >= 0; y--) {
            gr_shader_render_rows(&fl, y, y + 1, img);
        }
    } else {
        gr_shader_prepare_range(&fl, 0, w->mesh.n_verts);
        gr_shader_render_rows(&fl, 0, H, img);
    }
}

/* Compares the PPM encoding of img with the golden file; on a mismatch
 * writes the actual and diff images and fails. */
static void check_golden(const char *name, const gr_image *img, float exposure)
{
    char path[256], apath[256], dpath[256];
    unsigned char *ppm = NULL, *gold = NULL;
    size_t n = 0, gn = 0, i = 0, header = 0, differ = 0;
    gr_error err;

    snprintf(path, sizeof path, "%s/%s.ppm", GOLDEN_DIR, name);
    assert_int_equal(gr_ppm_encode(img, exposure, NULL, &ppm, &n, &err), GR_OK);
    if (getenv("GR_GOLDEN_UPDATE") != NULL) {
        gr_test_write_file(path, ppm, n);
        printf("golden: wrote %s\n", path);
        free(ppm);
        return;
    }
    gold = gr_test_read_file(path, &gn);
    if (gold != NULL && gn == n && memcmp(gold, ppm, n) == 0) {
        free(gold);
        free(ppm);
        return;
    }
    mkdir("build", 0777);
    mkdir(OUT_DIR, 0777);
    snprintf(apath, sizeof apath, "%s/%s_actual.ppm", OUT_DIR, name);
    snprintf(dpath, sizeof dpath, "%s/%s_diff.ppm", OUT_DIR, name);
    gr_test_write_file(apath, ppm, n);
    if (gold != NULL && gn == n) {
        unsigned char *diff = malloc(n);
        assert_non_null(diff);
        memcpy(diff, ppm, n);
        header = n - (size_t)(3 * W * H);
        for (i = header; i < n; i += 3) {
            int same = memcmp(gold + i, ppm + i, 3) == 0;
            differ += !same;
            diff[i] = same ? (unsigned char)(gold[i] / 3) : 255;
            diff[i + 1] = same ? (unsigned char)(gold[i + 1] / 3) : 0;
            diff[i + 2] = same ? (unsigned char)(gold[i + 2] / 3) : 0;
        }
        gr_test_write_file(dpath, diff, n);
        free(diff);
        print_error("golden: %s: %zu of %d pixels differ; see %s and %s\n", name, differ, W * H,
                    apath, dpath);
    } else {
        print_error("golden: %s: %s is missing or has another size; actual image in %s\n", name,
                    path, apath);
    }
    print_error("golden: if the change is intended, run `make golden` and say why in the commit\n");
    free(gold);
    free(ppm);
    fail();
}

/* exposure: the stops each golden image was made with (numbers, not the
 * default auto: 2 was the default before, open-sea.ini said -1). */
static void golden_case(const char *name, const char *scene_path, float exposure)
{
    world w;
    gr_image a, b;
    load(&w, scene_path);
    render(&w, &a, 0, 0);
    render(&w, &b, 1, 1);
    /* Row and vertex order must not matter (threads split them freely),
     * and the BVH must give the exhaustive loops' bits. */
    assert_memory_equal(a.rgb, b.rgb, sizeof(float) * 3 * W * H);
    check_golden(name, &a, exposure);
    free(a.rgb);
    free(b.rgb);
    unload(&w);
}

static void golden_builtin(void **state)
{
    (void)state;
    golden_case("builtin", NULL, 2.0f);
}

static void golden_paper(void **state)
{
    (void)state;
    golden_case("paper", "demos/paper.ini", 2.0f);
}

static void golden_open_sea(void **state)
{
    (void)state;
    golden_case("open-sea", "demos/open-sea.ini", -1.0f);
}

/* The golden check must be able to fail: a one-pixel change is caught. */
static void golden_detects_one_pixel(void **state)
{
    world w;
    gr_image a;
    unsigned char *ppm = NULL, *gold = NULL;
    size_t n = 0, gn = 0;
    gr_error err;
    (void)state;
    if (getenv("GR_GOLDEN_UPDATE") != NULL) {
        skip();
    }
    load(&w, NULL);
    render(&w, &a, 0, 0);
    {
        /* A dark pixel made bright, or a bright one dark: the 8-bit value
         * changes either way. */
        float *px = &a.rgb[3 * ((H / 2) * W + W / 2)];
        *px = (*px > 0.01f) ? 0.0f : 1000.0f;
    }
    assert_int_equal(gr_ppm_encode(&a, 2.0f, NULL, &ppm, &n, &err), GR_OK);
    gold = gr_test_read_file(GOLDEN_DIR "/builtin.ppm", &gn);
    assert_non_null(gold);
    assert_int_equal(gn, n);
    assert_int_not_equal(memcmp(gold, ppm, n), 0);
    free(gold);
    free(ppm);
    free(a.rgb);
    unload(&w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(golden_builtin),
        cmocka_unit_test(golden_paper),
        cmocka_unit_test(golden_open_sea),
        cmocka_unit_test(golden_detects_one_pixel),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
