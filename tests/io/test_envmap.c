/*
 * test_envmap.c - the PFM and Radiance .hdr readers and gr_envmap_load:
 * PFM round trips through gr_pfm_encode (bit-identical, rows top-down),
 * hand-built big- and little-endian and grey files, hand-built .hdr files
 * (flat and run-length scanlines, EXPOSURE), exact RGBE decoding, and a
 * clear error for every kind of malformed input.
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grotto/io.h"
#include "gr_test.h"

/* ---- byte buffers ------------------------------------------------------------ */

typedef struct buf {
    unsigned char d[1 << 16];
    size_t n;
} buf;

static void put_str(buf *b, const char *s)
{
    size_t n = strlen(s);
    memcpy(b->d + b->n, s, n);
    b->n += n;
}

static void put_byte(buf *b, unsigned v)
{
    b->d[b->n++] = (unsigned char)v;
}

static void put_f32(buf *b, float f, int little)
{
    uint32_t u = 0;
    memcpy(&u, &f, 4);
    if (little) {
        put_byte(b, u & 0xff);
        put_byte(b, (u >> 8) & 0xff);
        put_byte(b, (u >> 16) & 0xff);
        put_byte(b, u >> 24);
    } else {
        put_byte(b, u >> 24);
        put_byte(b, (u >> 16) & 0xff);
        put_byte(b, (u >> 8) & 0xff);
        put_byte(b, u & 0xff);
    }
}

static void expect_pfm_error(const buf *b, gr_status code, const char *msg)
{
    gr_envmap m;
    gr_error err;
    gr_error_clear(&err);
    assert_int_equal(gr_pfm_parse(b->d, b->n, "sky.pfm", NULL, &m, &err), code);
    assert_string_equal(err.msg, msg);
    assert_null(m.rgb);
    assert_int_equal(m.width, 0);
    assert_int_equal(m.height, 0);
}

static void expect_hdr_error(const buf *b, gr_status code, const char *msg)
{
    gr_envmap m;
    gr_error err;
    gr_error_clear(&err);
    assert_int_equal(gr_hdr_parse(b->d, b->n, "sky.hdr", NULL, &m, &err), code);
    assert_string_equal(err.msg, msg);
    assert_null(m.rgb);
    assert_int_equal(m.width, 0);
}

/* ---- PFM ------------------------------------------------------------------------ */

static void test_pfm_round_trip(void **state)
{
    float px[3 * 4 * 3];
    gr_image img;
    unsigned char *enc = NULL;
    size_t n = 0;
    gr_envmap m;
    gr_error err;
    int i = 0;
    (void)state;
    for (i = 0; i < 36; i++) {
        px[i] = (float)i * 0.37f + 1e-3f * (float)(i * i);
    }
    px[5] = 0.0f;
    px[6] = 1e-40f; /* subnormal survives */
    px[7] = 3.0e38f;
    img.width = 4;
    img.height = 3;
    img.rgb = px;
    assert_int_equal(gr_pfm_encode(&img, NULL, &enc, &n, &err), GR_OK);
    assert_int_equal(gr_pfm_parse(enc, n, "rt.pfm", NULL, &m, &err), GR_OK);
    assert_int_equal(m.width, 4);
    assert_int_equal(m.height, 3);
    assert_memory_equal(m.rgb, px, sizeof px);
    gr_envmap_free(&m, NULL);
    assert_null(m.rgb);
    free(enc);
}

static void test_pfm_byte_orders_and_grey(void **state)
{
    static buf b;
    gr_envmap m;
    gr_error err;
    int little = 0;
    (void)state;
    for (little = 0; little < 2; little++) {
        /* 2 x 2, file rows bottom-up: bottom row first. Flexible
         * whitespace between header fields. */
        b.n = 0;
        put_str(&b, little ? "PF\n2 2\n-1.0\n" : "PF \t 2\n\n 2\r\n+4.5\n");
        put_f32(&b, 1.0f, little); /* bottom-left */
        put_f32(&b, 2.0f, little);
        put_f32(&b, 3.0f, little);
        put_f32(&b, 4.0f, little); /* bottom-right */
        put_f32(&b, 5.0f, little);
        put_f32(&b, 6.0f, little);
        put_f32(&b, 7.0f, little); /* top-left */
        put_f32(&b, 8.0f, little);
        put_f32(&b, 9.0f, little);
        put_f32(&b, 10.0f, little); /* top-right */
        put_f32(&b, 11.0f, little);
        put_f32(&b, 0.5f, little);
        assert_int_equal(gr_pfm_parse(b.d, b.n, "sky.pfm", NULL, &m, &err), GR_OK);
        assert_true(m.rgb[0] == 7.0f && m.rgb[2] == 9.0f && m.rgb[3] == 10.0f && m.rgb[5] == 0.5f);
        assert_true(m.rgb[6] == 1.0f && m.rgb[11] == 6.0f);
        gr_envmap_free(&m, NULL);
    }
    /* Grey: expanded to RGB. */
    b.n = 0;
    put_str(&b, "Pf\n3 1\n-1\n");
    put_f32(&b, 0.25f, 1);
    put_f32(&b, 0.0f, 1);
    put_f32(&b, 8.0f, 1);
    put_str(&b, "trailing bytes are ignored");
    assert_int_equal(gr_pfm_parse(b.d, b.n, "grey.pfm", NULL, &m, &err), GR_OK);
    assert_int_equal(m.width, 3);
    assert_int_equal(m.height, 1);
    assert_true(m.rgb[0] == 0.25f && m.rgb[1] == 0.25f && m.rgb[2] == 0.25f);
    assert_true(m.rgb[3] == 0.0f && m.rgb[8] == 8.0f);
    gr_envmap_free(&m, NULL);
}

static void test_pfm_errors(void **state)
{
    static buf b;
    (void)state;
    b.n = 0;
    put_str(&b, "P6\n1 1\n255\nabc");
    expect_pfm_error(&b, GR_EFORMAT, "sky.pfm: not a PFM file (no PF or Pf magic)");
    b.n = 0;
    put_str(&b, "PF\n0 1\n-1\n");
    expect_pfm_error(&b, GR_EFORMAT, "sky.pfm:2: PFM header: width and height must be integers in 1..32768");
    b.n = 0;
    put_str(&b, "PF\n32769 1\n-1\n");
    expect_pfm_error(&b, GR_EFORMAT, "sky.pfm:2: PFM header: width and height must be integers in 1..32768");
    b.n = 0;
    put_str(&b, "PF\n-2 1\n-1\n");
    expect_pfm_error(&b, GR_EFORMAT, "sky.pfm:2: PFM header: width and height must be integers in 1..32768");
    b.n = 0;
    put_str(&b, "PF\n2 1x\n-1\n");
    expect_pfm_error(&b, GR_EFORMAT, "sky.pfm:2: PFM header: width and height must be integers in 1..32768");
    b.n = 0;
    put_str(&b, "PF\n2 1\n");
    expect_pfm_error(&b, GR_EFORMAT, "sky.pfm:3: PFM header: missing scale");
    b.n = 0;
    put_str(&b, "PF\n2 1\n0\n");
    expect_pfm_error(&b, GR_EFORMAT,
                     "sky.pfm:3: PFM header: bad scale '0' (negative = little-endian, positive = big-endian)");
    b.n = 0;
    put_str(&b, "PF\n2 1\nabc\n");
    expect_pfm_error(&b, GR_EFORMAT,
                     "sky.pfm:3: PFM header: bad scale 'abc' (negative = little-endian, positive = big-endian)");
    b.n = 0;
    put_str(&b, "PF\n2 1\n-1");
    expect_pfm_error(&b, GR_EFORMAT, "sky.pfm:3: PFM header: no whitespace after the scale");
    b.n = 0;
    put_str(&b, "PF\n2 1\n-1\n");
    put_f32(&b, 1.0f, 1);
    expect_pfm_error(&b, GR_EFORMAT, "sky.pfm:4: truncated: 4 bytes of pixel data after the header, need 24");
    b.n = 0;
    put_str(&b, "PF\n32768 32768\n-1\n");
    expect_pfm_error(&b, GR_EFORMAT, "sky.pfm:4: truncated: 0 bytes of pixel data after the header, need 12884901888");
    /* Bad values: texel (column, row from the top). */
    b.n = 0;
    put_str(&b, "PF\n2 2\n-1\n");
    put_f32(&b, 1.0f, 1);
    put_f32(&b, 1.0f, 1);
    put_f32(&b, 1.0f, 1);
    put_f32(&b, 1.0f, 1);
    put_f32(&b, NAN, 1); /* bottom row (row 1), column 1 */
    put_f32(&b, 1.0f, 1);
    put_f32(&b, 1.0f, 1);
    put_f32(&b, 1.0f, 1);
    put_f32(&b, 1.0f, 1);
    put_f32(&b, 1.0f, 1);
    put_f32(&b, 1.0f, 1);
    put_f32(&b, 1.0f, 1);
    expect_pfm_error(&b, GR_EFORMAT, "sky.pfm: texel (1, 1) is not finite");
    b.n = 0;
    put_str(&b, "Pf\n2 1\n-1\n");
    put_f32(&b, 1.0f, 1);
    put_f32(&b, INFINITY, 1);
    expect_pfm_error(&b, GR_EFORMAT, "sky.pfm: texel (1, 0) is not finite");
    b.n = 0;
    put_str(&b, "Pf\n2 1\n1\n");
    put_f32(&b, -0.5f, 0);
    put_f32(&b, 1.0f, 0);
    expect_pfm_error(&b, GR_EFORMAT, "sky.pfm: texel (0, 0) is negative");
}

/* ---- Radiance .hdr ------------------------------------------------------------- */

static void test_hdr_flat(void **state)
{
    static buf b;
    gr_envmap m;
    gr_error err;
    (void)state;
    b.n = 0;
    put_str(&b, "#?RADIANCE\n# a comment\nFORMAT=32-bit_rle_rgbe\nSOFTWARE=test\n\n-Y 2 +X 3\n");
    /* top row */
    put_byte(&b, 128); put_byte(&b, 64); put_byte(&b, 0); put_byte(&b, 129);  /* (128.5, 64.5, 0.5) / 128 */
    put_byte(&b, 0); put_byte(&b, 0); put_byte(&b, 0); put_byte(&b, 0);        /* black */
    put_byte(&b, 255); put_byte(&b, 255); put_byte(&b, 255); put_byte(&b, 136); /* 255.5 */
    /* bottom row */
    put_byte(&b, 200); put_byte(&b, 7); put_byte(&b, 9); put_byte(&b, 0);      /* e = 0: black */
    put_byte(&b, 1); put_byte(&b, 2); put_byte(&b, 3); put_byte(&b, 1);        /* tiny, exact */
    put_byte(&b, 16); put_byte(&b, 32); put_byte(&b, 48); put_byte(&b, 255);
    assert_int_equal(gr_hdr_parse(b.d, b.n, "sky.hdr", NULL, &m, &err), GR_OK);
    assert_int_equal(m.width, 3);
    assert_int_equal(m.height, 2);
    assert_true(m.rgb[0] == 128.5f / 256.0f * 2.0f);
    assert_true(m.rgb[1] == 64.5f / 128.0f);
    assert_true(m.rgb[2] == 0.5f / 128.0f);
    assert_true(m.rgb[3] == 0.0f && m.rgb[4] == 0.0f && m.rgb[5] == 0.0f);
    assert_true(m.rgb[6] == 255.5f && m.rgb[8] == 255.5f);
    assert_true(m.rgb[9] == 0.0f && m.rgb[10] == 0.0f && m.rgb[11] == 0.0f);
    /* (m + 0.5) 2^(1 - 136), exactly: compare with ldexp in double. */
    assert_true((double)m.rgb[12] == ldexp(1.5, -135));
    assert_true((double)m.rgb[13] == ldexp(2.5, -135));
    assert_true((double)m.rgb[14] == ldexp(3.5, -135));
    assert_true((double)m.rgb[15] == ldexp(16.5, 119));
    assert_true((double)m.rgb[17] == ldexp(48.5, 119));
    gr_envmap_free(&m, NULL);
}

/* The new-style RLE scanline of one row: the 4 channels as given. */
static void put_rle_row(buf *b, int w, const unsigned char *ch)
{
    int c = 0, x = 0;
    put_byte(b, 2);
    put_byte(b, 2);
    put_byte(b, (unsigned)w >> 8);
    put_byte(b, (unsigned)w & 0xff);
    for (c = 0; c < 4; c++) {
        const unsigned char *v = ch + (size_t)c * (size_t)w;
        x = 0;
        while (x < w) {
            int run = 1;
            while (x + run < w && run < 127 && v[x + run] == v[x]) {
                run++;
            }
            if (run >= 3) {
                put_byte(b, 128u + (unsigned)run);
                put_byte(b, v[x]);
                x += run;
            } else {
                /* a literal stretch up to the next run of 3 */
                int n = 0;
                while (x + n < w && n < 128 &&
                       !(x + n + 2 < w && v[x + n] == v[x + n + 1] && v[x + n] == v[x + n + 2])) {
                    n++;
                }
                if (n == 0) {
                    n = 1;
                }
                put_byte(b, (unsigned)n);
                memcpy(b->d + b->n, v + x, (size_t)n);
                b->n += (size_t)n;
                x += n;
            }
        }
    }
}

static void test_hdr_rle(void **state)
{
    enum { W = 300, H = 3 };
    static unsigned char ch[H][4 * W];
    static buf b;
    gr_envmap m;
    gr_error err;
    int x = 0, y = 0, c = 0;
    (void)state;
    for (y = 0; y < H; y++) {
        for (x = 0; x < W; x++) {
            ch[y][0 * W + x] = (unsigned char)((x < 200) ? 100 : x);      /* a long run, then literals */
            ch[y][1 * W + x] = (unsigned char)(x * 7 + y);
            ch[y][2 * W + x] = (unsigned char)((x / 10) * 3);
            ch[y][3 * W + x] = (unsigned char)(128 + y);
        }
    }
    b.n = 0;
    put_str(&b, "#?RGBE\nEXPOSURE=2\nEXPOSURE=0.25\n\n-Y 3 +X 300\n");
    for (y = 0; y < H; y++) {
        put_rle_row(&b, W, ch[y]);
    }
    assert_int_equal(gr_hdr_parse(b.d, b.n, "sky.hdr", NULL, &m, &err), GR_OK);
    assert_int_equal(m.width, W);
    assert_int_equal(m.height, H);
    for (y = 0; y < H; y++) {
        for (x = 0; x < W; x++) {
            for (c = 0; c < 3; c++) {
                /* EXPOSURE product 0.5: values are divided by it. */
                double want = ldexp((double)ch[y][c * W + x] + 0.5, ch[y][3 * W + x] - 136) / 0.5;
                assert_true((double)m.rgb[((size_t)y * W + (size_t)x) * 3 + (size_t)c] == want);
            }
        }
    }
    gr_envmap_free(&m, NULL);
    /* The longest run (count byte 255: 127 copies) and the longest literal
     * stretch (count byte 128: 128 bytes). */
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 1 +X 255\n");
    put_byte(&b, 2); put_byte(&b, 2); put_byte(&b, 0); put_byte(&b, 255);
    for (c = 0; c < 4; c++) {
        put_byte(&b, 255); put_byte(&b, (unsigned)(c + 1));
        put_byte(&b, 128);
        for (x = 0; x < 128; x++) {
            put_byte(&b, (unsigned)x);
        }
    }
    assert_int_equal(gr_hdr_parse(b.d, b.n, "sky.hdr", NULL, &m, &err), GR_OK);
    assert_true((double)m.rgb[0] == ldexp(1.5, 4 - 136));
    assert_true((double)m.rgb[3 * 126 + 1] == ldexp(2.5, 4 - 136));
    assert_true(m.rgb[3 * 127 + 1] == 0.0f); /* literal exponent 0: black */
    assert_true((double)m.rgb[3 * 128 + 0] == ldexp(1.5, 1 - 136));
    assert_true((double)m.rgb[3 * 254 + 2] == ldexp(127.5, 127 - 136));
    gr_envmap_free(&m, NULL);
}

static void test_hdr_errors(void **state)
{
    static buf b;
    (void)state;
    b.n = 0;
    put_str(&b, "#?RADIANCEX\n\n-Y 1 +X 1\n");
    expect_hdr_error(&b, GR_EFORMAT, "sky.hdr:1: not a Radiance .hdr file (no #?RADIANCE or #?RGBE)");
    b.n = 0;
    put_str(&b, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n");
    expect_hdr_error(&b, GR_EFORMAT,
                     "sky.hdr:3: header ends without the empty line before the resolution");
    b.n = 0;
    put_str(&b, "#?RADIANCE\nGAMMA=1\nFORMAT=32-bit_rle_xyze\n\n-Y 1 +X 1\n");
    expect_hdr_error(&b, GR_EFORMAT,
                     "sky.hdr:3: XYZE .hdr files are not supported (need FORMAT=32-bit_rle_rgbe)");
    b.n = 0;
    put_str(&b, "#?RADIANCE\nFORMAT=foo\n\n-Y 1 +X 1\n");
    expect_hdr_error(&b, GR_EFORMAT, "sky.hdr:2: unknown FORMAT 'foo' (need 32-bit_rle_rgbe)");
    b.n = 0;
    put_str(&b, "#?RADIANCE\nEXPOSURE=-1\n\n-Y 1 +X 1\n");
    expect_hdr_error(&b, GR_EFORMAT, "sky.hdr:2: EXPOSURE must be a positive number");
    b.n = 0;
    put_str(&b, "#?RADIANCE\nEXPOSURE=abc\n\n-Y 1 +X 1\n");
    expect_hdr_error(&b, GR_EFORMAT, "sky.hdr:2: EXPOSURE must be a positive number");
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n");
    expect_hdr_error(&b, GR_EFORMAT, "sky.hdr:3: missing resolution line");
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n+Y 1 +X 1\n");
    expect_hdr_error(&b, GR_EFORMAT,
                     "sky.hdr:3: orientation '+Y ... +X' is not supported (only the standard '-Y H +X W')");
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n+X 4 -Y 1\n");
    expect_hdr_error(&b, GR_EFORMAT,
                     "sky.hdr:3: orientation '+X ... -Y' is not supported (only the standard '-Y H +X W')");
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 1 +X\n");
    expect_hdr_error(&b, GR_EFORMAT, "sky.hdr:3: bad resolution line '-Y 1 +X'");
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 1 +X 2 junk\n");
    expect_hdr_error(&b, GR_EFORMAT, "sky.hdr:3: bad resolution line '-Y 1 +X 2 junk'");
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 0 +X 2\n");
    expect_hdr_error(&b, GR_ERANGE, "sky.hdr:3: size out of range (1..32768 each) in '-Y 0 +X 2'");
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 1 +X 99999999999999999999\n");
    expect_hdr_error(&b, GR_ERANGE, "sky.hdr:3: size out of range (1..32768 each) in '-Y 1 +X 99999999999999999999'");
    /* Scanline data. */
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 2 +X 2\n"); /* 22 bytes of header */
    put_str(&b, "\x10\x10\x10\x80\x10\x10\x10\x80\x10\x10");
    expect_hdr_error(&b, GR_EFORMAT, "sky.hdr: scanline 1 (byte 30): data ends early");
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 1 +X 3\n");
    put_str(&b, "\x10\x10\x10\x80\x01\x01\x01\x05\x10\x10\x10\x80");
    expect_hdr_error(&b, GR_EFORMAT,
                     "sky.hdr: scanline 0 (byte 26): old-style run-length encoding is not supported "
                     "(re-save the file with a current Radiance or other tool)");
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 1 +X 8\n");
    put_byte(&b, 2); put_byte(&b, 2); put_byte(&b, 0); put_byte(&b, 9);
    expect_hdr_error(&b, GR_EFORMAT,
                     "sky.hdr: scanline 0 (byte 22): RLE width 9 does not match the image width 8");
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 1 +X 8\n");
    put_byte(&b, 2); put_byte(&b, 2); put_byte(&b, 0); put_byte(&b, 8);
    put_byte(&b, 128 + 5); put_byte(&b, 1); put_byte(&b, 128 + 4); put_byte(&b, 1);
    expect_hdr_error(&b, GR_EFORMAT, "sky.hdr: scanline 0 (byte 28): run overflows the row");
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 1 +X 8\n");
    put_byte(&b, 2); put_byte(&b, 2); put_byte(&b, 0); put_byte(&b, 8);
    put_byte(&b, 7); put_byte(&b, 1); put_byte(&b, 1); put_byte(&b, 1); put_byte(&b, 1);
    put_byte(&b, 1); put_byte(&b, 1); put_byte(&b, 1); put_byte(&b, 2);
    expect_hdr_error(&b, GR_EFORMAT, "sky.hdr: scanline 0 (byte 34): run overflows the row");
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 1 +X 8\n");
    put_byte(&b, 2); put_byte(&b, 2); put_byte(&b, 0); put_byte(&b, 8);
    put_byte(&b, 128 + 8); put_byte(&b, 1); put_byte(&b, 8); put_byte(&b, 1);
    expect_hdr_error(&b, GR_EFORMAT, "sky.hdr: scanline 0 (byte 29): data ends early");
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 1 +X 8\n");
    put_byte(&b, 2); put_byte(&b, 2); put_byte(&b, 0); put_byte(&b, 8);
    put_byte(&b, 128 + 8);
    expect_hdr_error(&b, GR_EFORMAT, "sky.hdr: scanline 0 (byte 27): data ends early");
    /* An EXPOSURE tiny enough to overflow a texel to +inf. */
    b.n = 0;
    put_str(&b, "#?RADIANCE\nEXPOSURE=1e-29\n\n-Y 1 +X 1\n");
    put_byte(&b, 255); put_byte(&b, 1); put_byte(&b, 1); put_byte(&b, 255);
    expect_hdr_error(&b, GR_EFORMAT, "sky.hdr: texel (0, 0) is not finite");
}

/* ---- files --------------------------------------------------------------------- */

static void test_load_by_content(void **state)
{
    static buf b;
    char path[128];
    gr_envmap m;
    gr_error err;
    (void)state;
    /* A PFM named .hdr is still read as PFM: the content decides. */
    b.n = 0;
    put_str(&b, "Pf\n1 1\n-1\n");
    put_f32(&b, 2.0f, 1);
    snprintf(path, sizeof path, "%s/sky.hdr", gr_test_tmpdir());
    gr_test_write_file(path, b.d, b.n);
    assert_int_equal(gr_envmap_load(path, NULL, &m, &err), GR_OK);
    assert_true(m.width == 1 && m.rgb[0] == 2.0f && m.rgb[2] == 2.0f);
    gr_envmap_free(&m, NULL);

    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 1 +X 1\n");
    put_byte(&b, 128); put_byte(&b, 128); put_byte(&b, 128); put_byte(&b, 129);
    snprintf(path, sizeof path, "%s/sky.pfm", gr_test_tmpdir());
    gr_test_write_file(path, b.d, b.n);
    assert_int_equal(gr_envmap_load(path, NULL, &m, &err), GR_OK);
    assert_true(m.rgb[0] == 257.0f / 256.0f);
    gr_envmap_free(&m, NULL);

    snprintf(path, sizeof path, "%s/sky.png", gr_test_tmpdir());
    gr_test_write_file(path, "\x89PNG\r\n\x1a\n", 8);
    assert_int_equal(gr_envmap_load(path, NULL, &m, &err), GR_EFORMAT);
    assert_null(m.rgb);
    {
        char want[256];
        snprintf(want, sizeof want,
                 "%s: unknown environment map format (expected PFM or Radiance .hdr)", path);
        assert_string_equal(err.msg, want);
    }
    snprintf(path, sizeof path, "%s/empty.hdr", gr_test_tmpdir());
    gr_test_write_file(path, "", 0);
    assert_int_equal(gr_envmap_load(path, NULL, &m, &err), GR_EFORMAT);
    snprintf(path, sizeof path, "%s/missing.hdr", gr_test_tmpdir());
    assert_int_equal(gr_envmap_load(path, NULL, &m, &err), GR_EIO);
    assert_non_null(strstr(err.msg, "missing.hdr"));
    /* Errors name the file. */
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 1 +X 2\n");
    snprintf(path, sizeof path, "%s/short.hdr", gr_test_tmpdir());
    gr_test_write_file(path, b.d, b.n);
    assert_int_equal(gr_envmap_load(path, NULL, &m, &err), GR_EFORMAT);
    {
        char want[256];
        snprintf(want, sizeof want, "%s: scanline 0 (byte 22): data ends early", path);
        assert_string_equal(err.msg, want);
    }
}

/* ---- allocation failures ------------------------------------------------------ */

static void test_alloc_failures(void **state)
{
    static buf b;
    gr_test_counter c;
    gr_allocator a;
    gr_envmap m;
    gr_error err;
    long k = 0, total = 0;
    (void)state;
    a.realloc = gr_test_count_realloc;
    a.ud = &c;
    b.n = 0;
    put_str(&b, "#?RADIANCE\n\n-Y 1 +X 1\n");
    put_byte(&b, 1); put_byte(&b, 2); put_byte(&b, 3); put_byte(&b, 128);
    memset(&c, 0, sizeof c);
    assert_int_equal(gr_hdr_parse(b.d, b.n, "a.hdr", &a, &m, &err), GR_OK);
    gr_envmap_free(&m, &a);
    assert_int_equal(c.live, 0);
    total = c.calls;
    for (k = 1; k <= total; k++) {
        memset(&c, 0, sizeof c);
        c.fail_at = k;
        assert_int_equal(gr_hdr_parse(b.d, b.n, "a.hdr", &a, &m, &err), GR_ENOMEM);
        assert_null(m.rgb);
        assert_int_equal(c.live, 0);
    }
    b.n = 0;
    put_str(&b, "PF\n1 1\n-1\n");
    put_f32(&b, 1.0f, 1);
    put_f32(&b, 1.0f, 1);
    put_f32(&b, 1.0f, 1);
    memset(&c, 0, sizeof c);
    c.fail_at = 1;
    assert_int_equal(gr_pfm_parse(b.d, b.n, "a.pfm", &a, &m, &err), GR_ENOMEM);
    assert_string_equal(err.msg, "a.pfm: out of memory for 1x1 texels");
    assert_int_equal(c.live, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pfm_round_trip),
        cmocka_unit_test(test_pfm_byte_orders_and_grey),
        cmocka_unit_test(test_pfm_errors),
        cmocka_unit_test(test_hdr_flat),
        cmocka_unit_test(test_hdr_rle),
        cmocka_unit_test(test_hdr_errors),
        cmocka_unit_test(test_load_by_content),
        cmocka_unit_test(test_alloc_failures),
    };
    return cmocka_run_group_tests(tests, gr_test_tmpdir_setup, gr_test_tmpdir_teardown);
}
