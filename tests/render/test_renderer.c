/*
 * test_renderer.c - the whole-pipeline API (grotto/render.h): its errors
 * and limits, and that every way of running it gives the same bits: a
 * misaligned block, the frame whole or in bands, the fields precomputed or
 * loaded from their cache bytes, the items in any order on any number of
 * threads. The oracle for each is the plain serial whole-frame render of
 * the same scene (the CLI's goldens pin that one).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "grotto/render.h"

#define W 24
#define H 18

/* A small scene: the built-in grotto on tiny grids, fast path. */
static void small_scene(gr_scene *s)
{
    gr_scene_default(s);
    s->image.width = W;
    s->image.height = H;
    s->render.floor_grid[0] = s->render.floor_grid[1] = 4;
    s->render.volume_grid[0] = s->render.volume_grid[1] = 4;
    s->render.volume_grid[2] = 2;
    s->render.rays = 8;
    s->render.steps = 4;
    s->waves.grid = 16;
}

typedef struct rend {
    gr_renderer r;
    unsigned char *raw;
    float px[3 * W * H];
} rend;

/* Sets up rd over a block offset bytes into its allocation. */
static void setup(rend *rd, const gr_renderer_desc *d, size_t offset)
{
    gr_error err;
    size_t bytes = 0;
    assert_int_equal(gr_renderer_size(d, &bytes, &err), GR_OK);
    rd->raw = (unsigned char *)malloc(bytes + offset);
    assert_non_null(rd->raw);
    if (gr_renderer_init(&rd->r, d, rd->raw + offset, bytes, &err) != GR_OK) {
        fail_msg("init: %s", err.msg);
    }
}

static void frame(rend *rd)
{
    gr_image img;
    gr_error err;
    img.width = W;
    img.height = H;
    img.rgb = rd->px;
    if (gr_renderer_frame(&rd->r, 0.0, &img, &err) != GR_OK) {
        fail_msg("frame: %s", err.msg);
    }
}

static void plain(gr_scene *s, gr_renderer_desc *d, rend *rd)
{
    small_scene(s);
    memset(d, 0, sizeof *d);
    d->scene = s;
    setup(rd, d, 0);
    frame(rd);
}

static void test_errors(void **state)
{
    gr_scene s;
    gr_renderer_desc d;
    gr_renderer r;
    gr_error err;
    gr_mesh m;
    size_t bytes = 0;
    unsigned char small[64];
    (void)state;
    small_scene(&s);
    memset(&d, 0, sizeof d);
    assert_int_equal(gr_renderer_size(&d, &bytes, &err), GR_EINVAL);
    assert_string_equal(err.msg, "renderer: no scene given");
    d.scene = &s;
    memset(&m, 0, sizeof m);
    d.mesh = &m;
    assert_int_equal(gr_renderer_size(&d, &bytes, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "built-in one, but a mesh was given"));
    d.mesh = NULL;
    s.cave.builtin = 0;
    strcpy(s.cave.obj, "cave.obj");
    assert_int_equal(gr_renderer_size(&d, &bytes, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "cave.obj: load it"));
    small_scene(&s);
    s.sky.kind = GR_SKY_ENVMAP;
    strcpy(s.sky.envmap, "sky.hdr");
    assert_int_equal(gr_renderer_size(&d, &bytes, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "sky.hdr"));
    small_scene(&s);
    d.aov = GR_AOV_COUNT;
    assert_int_equal(gr_renderer_size(&d, &bytes, &err), GR_EINVAL);
    d.aov = GR_AOV_BEAUTY;
    s.image.width = 0; /* gr_scene_validate's */
    assert_int_not_equal(gr_renderer_size(&d, &bytes, &err), GR_OK);
    small_scene(&s);
    assert_int_equal(gr_renderer_size(&d, &bytes, &err), GR_OK);
    assert_true(bytes > sizeof small);
    assert_int_equal(gr_renderer_init(&r, &d, small, sizeof small, &err), GR_ERANGE);
    assert_non_null(strstr(err.msg, "bytes given, the scene needs"));
    assert_int_equal(gr_renderer_init(&r, &d, NULL, bytes, &err), GR_EINVAL);
}

static void test_wrong_image(void **state)
{
    static rend rd;
    gr_scene s;
    gr_renderer_desc d;
    gr_image img;
    gr_error err;
    (void)state;
    small_scene(&s);
    memset(&d, 0, sizeof d);
    d.scene = &s;
    d.primary = GR_PRIMARY_RAYCAST;
    s.render.method = GR_METHOD_FIRST_LIGHT;
    setup(&rd, &d, 0);
    img.width = W + 1;
    img.height = H;
    img.rgb = rd.px;
    assert_int_equal(gr_renderer_frame(&rd.r, 0.0, &img, &err), GR_EINVAL);
    assert_non_null(strstr(err.msg, "24 x 18"));
    /* no fields to load for first light */
    assert_int_equal(gr_renderer_load_fields(&rd.r, "x", 1, NULL, &err), GR_EINVAL);
    free(rd.raw);
}

/* Any alignment of the block gives the same bits. */
static void test_misaligned(void **state)
{
    static rend a, b;
    gr_scene s;
    gr_renderer_desc d;
    (void)state;
    plain(&s, &d, &a);
    setup(&b, &d, 3);
    frame(&b);
    assert_memory_equal(a.px, b.px, sizeof a.px);
    free(a.raw);
    free(b.raw);
}

/* Bands, in order, hold the whole frame's rows. */
typedef struct collect {
    float px[3 * W * H];
    int next_y, calls;
} collect;

static gr_status band(void *user, const gr_image *rows, int y0, gr_error *err)
{
    collect *c = (collect *)user;
    (void)err;
    assert_int_equal(y0, c->next_y);
    assert_int_equal(rows->width, W);
    assert_true(rows->height >= 1 && y0 + rows->height <= H);
    memcpy(&c->px[3 * W * y0], rows->rgb, sizeof(float) * 3u * W * (size_t)rows->height);
    c->next_y = y0 + rows->height;
    c->calls++;
    return GR_OK;
}

static gr_status band_fails(void *user, const gr_image *rows, int y0, gr_error *err)
{
    (void)user;
    (void)rows;
    return gr_error_set(err, GR_EIO, "stop at row %d", y0);
}

static void test_bands(void **state)
{
    static rend a;
    static collect c;
    gr_scene s;
    gr_renderer_desc d;
    gr_error err;
    int p = 0;
    (void)state;
    for (p = 0; p < 2; p++) {
        small_scene(&s);
        memset(&d, 0, sizeof d);
        d.scene = &s;
        d.primary = (p == 0) ? GR_PRIMARY_RASTER : GR_PRIMARY_RAYCAST;
        setup(&a, &d, 0);
        frame(&a);
        memset(&c, 0, sizeof c);
        assert_int_equal(gr_renderer_frame_bands(&a.r, 0.0, band, &c, &err), GR_OK);
        assert_int_equal(c.next_y, H);
        assert_int_equal(c.calls, (H + gr_renderer_band_rows(&a.r) - 1) / gr_renderer_band_rows(&a.r));
        assert_memory_equal(a.px, c.px, sizeof a.px);
        assert_int_equal(gr_renderer_frame_bands(&a.r, 0.0, band_fails, &c, &err), GR_EIO);
        assert_string_equal(err.msg, "stop at row 0");
        free(a.raw);
    }
}

/* The fields from their cache bytes give the precomputed bits; a damaged
 * blob is refused and the fields are then computed. */
static void test_load_fields(void **state)
{
    static rend a, b;
    gr_scene s;
    gr_renderer_desc d;
    gr_cache_section sec[GR_RENDER_SECTIONS];
    gr_cache_result why = GR_CACHE_OK;
    gr_error err;
    uint64_t key = 0;
    unsigned char *blob = NULL;
    size_t len = 0;
    int n = 0;
    (void)state;
    plain(&s, &d, &a);
    n = gr_renderer_sections(&a.r, sec, &key);
    assert_int_equal(n, 2);
    len = gr_cache_encoded_size(sec, n);
    blob = (unsigned char *)malloc(len);
    assert_non_null(blob);
    assert_int_equal(gr_cache_encode(key, sec, n, blob, len, &err), GR_OK);
    setup(&b, &d, 0);
    assert_int_equal(gr_renderer_load_fields(&b.r, blob, len, &why, &err), GR_OK);
    assert_int_equal(why, GR_CACHE_OK);
    assert_true(b.r.stats.fields_loaded);
    frame(&b);
    assert_memory_equal(a.px, b.px, sizeof a.px);
    free(b.raw);
    /* a flipped byte in the data */
    blob[len / 2] ^= 0x40;
    setup(&b, &d, 0);
    assert_int_equal(gr_renderer_load_fields(&b.r, blob, len, &why, &err), GR_EFORMAT);
    assert_int_equal(why, GR_CACHE_CORRUPT);
    assert_string_equal(err.msg, "fields: checksum mismatch");
    frame(&b); /* precomputes */
    assert_memory_equal(a.px, b.px, sizeof a.px);
    free(b.raw);
    /* the blob of another scene */
    blob[len / 2] ^= 0x40;
    s.render.rays = 9;
    setup(&b, &d, 0);
    assert_int_equal(gr_renderer_load_fields(&b.r, blob, len, &why, &err), GR_EFORMAT);
    assert_int_equal(why, GR_CACHE_STALE);
    free(b.raw);
    free(blob);
    free(a.raw);
}

/* A thread hook that runs the items backwards, as 3 threads in turn. */
static int hook_calls = 0;
static void backwards(void *user, uint32_t n, gr_task_fn body, void *ctx)
{
    uint32_t i = n;
    (void)user;
    hook_calls++;
    while (i > 0) {
        i--;
        body(ctx, i, (int)(i % 3u));
    }
}

static void test_threads(void **state)
{
    static rend a, b;
    gr_scene s;
    gr_renderer_desc d;
    int p = 0;
    (void)state;
    for (p = 0; p < 2; p++) {
        small_scene(&s);
        if (p == 1) {
            s.render.method = GR_METHOD_REFERENCE;
            s.render.spp = 2;
        }
        memset(&d, 0, sizeof d);
        d.scene = &s;
        setup(&a, &d, 0);
        frame(&a);
        d.threads.n = 3;
        d.threads.run = backwards;
        hook_calls = 0;
        setup(&b, &d, 0);
        frame(&b);
        assert_true(hook_calls > 0);
        assert_memory_equal(a.px, b.px, sizeof a.px);
        free(a.raw);
        free(b.raw);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_errors),     cmocka_unit_test(test_wrong_image),
        cmocka_unit_test(test_misaligned), cmocka_unit_test(test_bands),
        cmocka_unit_test(test_load_fields), cmocka_unit_test(test_threads),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
