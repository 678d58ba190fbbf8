/*
 * board.c - grotto as a board runs it: no file system, no heap, no
 * threads. The paper's precomputed fields were made on a host
 * (`grotto render demos/board.ini --cache fields.cache`) and are compiled
 * into the binary (tools/bin2c.sh makes board_fields[] of the file); the
 * renderer lives in one static array; the frame is rendered in bands of
 * rows, each tone mapped and sent out as it is done, so the image is never
 * whole in memory. The output is a binary PPM on stdout: on a host the C
 * library's, on a bare-metal board (BOARD_SEMIHOST=1) semihosting's, with
 * demos/mps2/ as the board's start-up and memory map (make board-m4).
 *
 * The scene is demos/board.ini's, set in code; if the two ever differ, the
 * fields' key does not match and the board says so (and exits 1) rather
 * than render with fields of another scene.
 *
 * Built with GR_FIXED=1 (the fixed-point build: make board-m0plus, and
 * make board-test's second board) the frame is rendered by the integer
 * path of grotto/fixed.h: the renderer is prepared in float once (the sky
 * fit and the rock's sky light), converted into integers (gr_fx_init), and
 * every band is integers only, tone mapping included.
 *
 * Build on the host (make test does, and compares the bytes with the CLI's):
 *   make board && ./build/board/board > board.ppm
 */
#include <grotto/fixed.h>
#include <grotto/render.h>

#include <string.h>

#ifndef BOARD_SEMIHOST
#define BOARD_SEMIHOST 0
#endif
#if BOARD_SEMIHOST
/* demos/mps2/startup.c: semihosting's SYS_WRITE to the host's fd */
int board_write(int fd, const void *p, size_t n);
#else
#include <stdio.h>
static int board_write(int fd, const void *p, size_t n)
{
    FILE *f = (fd == 2) ? stderr : stdout;
    return fwrite(p, 1, n, f) == n && fflush(f) == 0;
}
#endif

extern const unsigned char board_fields[];
extern const unsigned long board_fields_len;

#define W 96
#define H 72

/* The renderer's block: gr_renderer_size of this scene is about 0.8 MB
 * on a 64-bit host (main() checks; BOARD_MEM overrides). */
#ifndef BOARD_MEM
#define BOARD_MEM (1200u * 1024u)
#endif
static unsigned char mem[BOARD_MEM];
static gr_renderer r;
static int put(const void *p, size_t n);
static uint8_t rgb8[3 * W * 16]; /* one band of 8-bit pixels */
#if GR_FIXED
/* the integer state: about 0.3 MB (main() checks; BOARD_FX_MEM overrides) */
#ifndef BOARD_FX_MEM
#define BOARD_FX_MEM (640u * 1024u)
#endif
static unsigned char fxmem[BOARD_FX_MEM];
static gr_fx fx;
static uint32_t rad[3 * W * 16]; /* one band of radiance */
static uint64_t scratch[(W * 8 + W * 24) / 8]; /* gr_fx_scratch_bytes at S = 1 */

/* The frame in integers, band by band. */
static gr_status fixed_frame(const gr_scene *s, size_t *need, gr_error *err)
{
    int y = 0;
    gr_renderer_prepare(&r);
    if (gr_fx_size(&r, need, err) != GR_OK) {
        return err->code;
    }
    if (*need > sizeof fxmem) {
        return gr_error_set(err, GR_ERANGE, "board: the integer state needs %zu bytes, over BOARD_FX_MEM",
                            *need);
    }
    if (gr_fx_init(&fx, &r, (float)s->image.exposure, (gr_tone)s->image.tone, fxmem, sizeof fxmem,
                   err) != GR_OK) {
        return err->code;
    }
    if (gr_fx_scratch_bytes(&fx) > sizeof scratch) {
        return gr_error_set(err, GR_ERANGE, "board: gr_fx_rows needs %zu bytes of scratch",
                            gr_fx_scratch_bytes(&fx));
    }
    for (y = 0; y < H; y += 16) {
        int n = (y + 16 <= H) ? 16 : H - y;
        gr_fx_rows(&fx, y, y + n, rad, scratch);
        gr_fx_tonemap(&fx, rad, 3u * W * (size_t)n, rgb8);
        if (!put(rgb8, 3u * W * (size_t)n)) {
            return gr_error_set(err, GR_EIO, "board: cannot write the image");
        }
    }
    return GR_OK;
}
#endif

static void board_scene(gr_scene *s)
{
    gr_scene_default(s); /* the built-in Blue Grotto, render.method fast */
    s->image.width = W;
    s->image.height = H;
    s->image.exposure = GR_R(5.5);
    s->image.exposure_auto = 0;
    s->render.floor_grid[0] = s->render.floor_grid[1] = 16;
    s->render.volume_grid[0] = s->render.volume_grid[1] = 16;
    s->render.volume_grid[2] = 2;
    s->render.rays = 48;
    s->render.steps = 8;
    s->render.sun_map = 0; /* sun_visibility = traced */
    /* single scattering: the glow's grid needs tens of megabytes, and the
     * integer frame has none */
    s->render.multiple = 0;
    s->waves.grid = 64;
}

static int put(const void *p, size_t n)
{
    return board_write(1, p, n);
}

/* A line on stderr: the three strings, then a newline. */
static void say(const char *a, const char *b, const char *c)
{
    (void)board_write(2, a, strlen(a));
    (void)board_write(2, b, strlen(b));
    (void)board_write(2, c, strlen(c));
    (void)board_write(2, "\n", 1);
}

/* v in decimal at the end of buf[0 .. 24); returns its first character. */
static char *dec(unsigned long v, char buf[24])
{
    char *p = buf + 23;
    *p = '\0';
    do {
        *--p = (char)('0' + (v % 10u));
        v /= 10u;
    } while (v != 0 && p > buf);
    return p;
}

#if !GR_FIXED
/* A band of rows: tone mapped as the PPM writer does, then out. */
static gr_status band(void *user, const gr_image *rows, int y0, gr_error *err)
{
    const gr_scene *s = (const gr_scene *)user;
    (void)y0;
    if ((size_t)rows->width * (size_t)rows->height * 3u > sizeof rgb8) {
        return gr_error_set(err, GR_ERANGE, "board: a band of %d rows is over the buffer",
                            rows->height);
    }
    gr_image_to_srgb8_tone(rows, (float)s->image.exposure, (gr_tone)s->image.tone, rgb8);
    if (!put(rgb8, (size_t)rows->width * (size_t)rows->height * 3u)) {
        return gr_error_set(err, GR_EIO, "board: cannot write the image");
    }
    return GR_OK;
}
#endif

int main(void)
{
    static gr_scene scene;
    gr_renderer_desc desc = {0};
    gr_error err;
    gr_cache_result why = GR_CACHE_OK;
    size_t need = 0;
    char b1[24], b2[24];
    static const char head[] = "P6\n96 72\n255\n"; /* W and H */

    board_scene(&scene);
    desc.scene = &scene; /* the built-in cave, one thread, the rasterizer */
    if (gr_renderer_size(&desc, &need, &err) != GR_OK) {
        goto fail;
    }
    if (need > sizeof mem) {
        say("board: the renderer needs ", dec((unsigned long)need, b1), " bytes, over BOARD_MEM");
        return 1;
    }
    if (gr_renderer_init(&r, &desc, mem, sizeof mem, &err) != GR_OK ||
        gr_renderer_load_fields(&r, board_fields, (size_t)board_fields_len, &why, &err) != GR_OK) {
        goto fail;
    }
    if (!put(head, sizeof head - 1)) {
        say("board: cannot write the image", "", "");
        return 1;
    }
#if GR_FIXED
    {
        size_t fneed = 0;
        char b3[24];
        if (fixed_frame(&scene, &fneed, &err) != GR_OK) {
            goto fail;
        }
        say("board: the frame in integers (fixed point); bytes of integer state: ",
            dec((unsigned long)fneed, b3), "");
    }
#else
    if (gr_renderer_frame_bands(&r, 0.0, band, &scene, &err) != GR_OK) {
        goto fail;
    }
#endif
    say("board: 96x72, no heap; bytes of fields: ", dec(board_fields_len, b1),
        "");
    say("board: bytes of renderer: ", dec((unsigned long)need, b2), "");
    return 0;
fail:
    say("board: ", err.msg, "");
    return 1;
}
