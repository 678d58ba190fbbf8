/*
 * image_write.c - image output: binary PPM, PFM and PNG encoders, and
 * gr_image_write, which picks one by the file extension and writes the
 * bytes atomically (gr_write_file_atomic).
 *
 * Formats:
 *  - PPM P6 (Netpbm, https://netpbm.sourceforge.net/doc/ppm.html):
 *    "P6\n<w> <h>\n255\n" then w*h RGB byte triples, rows top to bottom,
 *    tone mapped by gr_image_to_srgb8_tone (so the bytes are sRGB-encoded).
 *  - PFM (Debevec, https://www.pauldebevec.com/Research/HDR/PFM/):
 *    "PF\n<w> <h>\n-1\n" then 3 little-endian IEEE floats a pixel, rows
 *    BOTTOM to top as the format requires. The floats are the image's
 *    bits unchanged: unscaled linear radiance, NaN and all.
 *  - PNG (ISO/IEC 15948): 8-bit RGB, the same bytes as the PPM, written by
 *    stb_image_write (public domain, Sean Barrett) from the system header
 *    of Debian's libstb-dev - never copied into this repository - and only
 *    when the Makefile found it (GR_PNG=1).
 *
 * stb_image_write is wrapped so that it cannot abort, leak symbols or pull
 * in libm: every function is static (STB_IMAGE_WRITE_STATIC), its stdio
 * code is compiled out (STBI_WRITE_NO_STDIO), STBIW_ASSERT is a no-op, and
 * its deflate is replaced (STBIW_ZLIB_COMPRESS) by zlib_compress() below.
 * The replacement exists because stb's own compressor grows its buffers
 * with an unchecked realloc and writes through the result, which would
 * crash on out-of-memory; ours allocates its worst-case output size once
 * and checks. It is a greedy LZ77 with one hash probe and the fixed Huffman
 * codes of RFC 1951 section 3.2.6, falling back to stored blocks when that
 * would be larger, so its output is a pure function of the input.
 * Known stb limitation: if stb's own final malloc fails after compression,
 * it leaks the compressed buffer (stb_image_write 1.16); the call still
 * returns GR_ENOMEM.
 */
#include "grotto/io.h"
#include "io_int.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef GR_PNG
#define GR_PNG 0
#endif

#define NO_PNG_MSG                                                                             \
    "PNG output needs stb_image_write (Debian package libstb-dev); write .ppm or .pfm instead"

/* ---- common ------------------------------------------------------------- */

/* Checks img and returns 3 * w * h in *n (overflow-checked). */
static gr_status check_image(const gr_image *img, size_t *n, gr_error *err)
{
    size_t w = 0, h = 0;
    *n = 0;
    if (img == NULL || img->rgb == NULL) {
        return gr_error_set(err, GR_EINVAL, "image: no pixels");
    }
    if (img->width < 1 || img->height < 1) {
        return gr_error_set(err, GR_EINVAL, "image: size %dx%d (each must be >= 1)", img->width,
                            img->height);
    }
    w = (size_t)img->width;
    h = (size_t)img->height;
    if (w > SIZE_MAX / 3u / h / sizeof(float)) {
        return gr_error_set(err, GR_ERANGE, "image: %dx%d is too large", img->width, img->height);
    }
    *n = w * h * 3u;
    return GR_OK;
}

/* "<tag>\n<w> <h>\n<last>\n" into buf (at most 64 bytes); returns length. */
static size_t header(char *buf, const char *tag, int w, int h, const char *last)
{
    int n = snprintf(buf, 64, "%s\n%d %d\n%s\n", tag, w, h, last);
    return (n > 0 && n < 64) ? (size_t)n : 0;
}

gr_status gr_ppm_encode_tone(const gr_image *img, float exposure_stops, gr_tone tone,
                             const gr_allocator *a, unsigned char **out, size_t *size,
                             gr_error *err)
{
    char head[64];
    size_t n = 0, hl = 0;
    unsigned char *buf = NULL;
    gr_status st = GR_OK;

    *out = NULL;
    *size = 0;
    st = check_image(img, &n, err);
    if (st != GR_OK) {
        return st;
    }
    hl = header(head, "P6", img->width, img->height, "255");
    buf = (unsigned char *)gr__alloc(a, hl + n);
    if (buf == NULL) {
        return gr_error_set(err, GR_ENOMEM, "image: out of memory encoding PPM");
    }
    memcpy(buf, head, hl);
    gr_image_to_srgb8_tone(img, exposure_stops, tone, buf + hl);
    *out = buf;
    *size = hl + n;
    return GR_OK;
}

gr_status gr_ppm_encode(const gr_image *img, float exposure_stops, const gr_allocator *a,
                        unsigned char **out, size_t *size, gr_error *err)
{
    return gr_ppm_encode_tone(img, exposure_stops, GR_TONE_CLAMP, a, out, size, err);
}

gr_status gr_pfm_encode(const gr_image *img, const gr_allocator *a, unsigned char **out,
                        size_t *size, gr_error *err)
{
    char head[64];
    size_t n = 0, hl = 0, w3 = 0, row = 0, i = 0;
    unsigned char *buf = NULL, *p = NULL;
    gr_status st = GR_OK;

    *out = NULL;
    *size = 0;
    st = check_image(img, &n, err);
    if (st != GR_OK) {
        return st;
    }
    hl = header(head, "PF", img->width, img->height, "-1");
    buf = (unsigned char *)gr__alloc(a, hl + (n * 4u));
    if (buf == NULL) {
        return gr_error_set(err, GR_ENOMEM, "image: out of memory encoding PFM");
    }
    memcpy(buf, head, hl);
    p = buf + hl;
    w3 = (size_t)img->width * 3u;
    /* Bottom row first; bytes written explicitly little-endian so the
     * output is the same on a big-endian host. */
    for (row = (size_t)img->height; row-- > 0;) {
        const float *src = img->rgb + (row * w3);
        for (i = 0; i < w3; i++) {
            uint32_t u = 0;
            memcpy(&u, &src[i], 4);
            p[0] = (unsigned char)(u & 0xffu);
            p[1] = (unsigned char)((u >> 8) & 0xffu);
            p[2] = (unsigned char)((u >> 16) & 0xffu);
            p[3] = (unsigned char)(u >> 24);
            p += 4;
        }
    }
    *out = buf;
    *size = hl + (n * 4u);
    return GR_OK;
}

/* ---- PNG ---------------------------------------------------------------- */

#if GR_PNG

/* The deflate stream of RFC 1950 (zlib) / RFC 1951 (deflate) for stb. */

typedef struct bitw {
    unsigned char *p;
    size_t n;
    uint32_t bb; /* pending bits, LSB first */
    int bc;      /* how many */
} bitw;

static void put_bits(bitw *w, uint32_t bits, int count)
{
    w->bb |= bits << w->bc;
    w->bc += count;
    while (w->bc >= 8) {
        w->p[w->n++] = (unsigned char)(w->bb & 0xffu);
        w->bb >>= 8;
        w->bc -= 8;
    }
}

/* Huffman codes are sent most significant bit first (RFC 1951 3.1.1). */
static void put_code(bitw *w, uint32_t code, int len)
{
    uint32_t r = 0;
    int i = 0;
    for (i = 0; i < len; i++) {
        r = (r << 1) | ((code >> i) & 1u);
    }
    put_bits(w, r, len);
}

/* A literal/length symbol in the fixed code (RFC 1951 3.2.6). */
static void put_litlen(bitw *w, unsigned sym)
{
    if (sym <= 143) {
        put_code(w, 0x30u + sym, 8);
    } else if (sym <= 255) {
        put_code(w, 0x190u + (sym - 144), 9);
    } else if (sym <= 279) {
        put_code(w, sym - 256, 7);
    } else {
        put_code(w, 0xc0u + (sym - 280), 8);
    }
}

static const unsigned short len_base[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,
                                            15, 17, 19, 23, 27, 31, 35, 43, 51,  59,
                                            67, 83, 99, 115, 131, 163, 195, 227, 258};
static const unsigned char len_extra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                            2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
static const unsigned short dist_base[30] = {1,    2,    3,    4,    5,    7,     9,     13,
                                             17,   25,   33,   49,   65,   97,    129,   193,
                                             257,  385,  513,  769,  1025, 1537,  2049,  3073,
                                             4097, 6145, 8193, 12289, 16385, 24577};
static const unsigned char dist_extra[30] = {0, 0, 0, 0, 1, 1, 2, 2,  3,  3,  4,  4,  5,  5,  6,
                                             6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};

static void put_match(bitw *w, unsigned len, unsigned dist)
{
    int s = 28;
    while (len_base[s] > len) {
        s--;
    }
    put_litlen(w, 257u + (unsigned)s);
    put_bits(w, len - len_base[s], len_extra[s]);
    s = 29;
    while (dist_base[s] > dist) {
        s--;
    }
    put_code(w, (uint32_t)s, 5);
    put_bits(w, dist - dist_base[s], dist_extra[s]);
}

#define HASH_BITS 15
#define WINDOW 32768u
#define MAX_MATCH 258u

static uint32_t hash3(const unsigned char *p)
{
    uint32_t v = (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16);
    return (v * 2654435761u) >> (32 - HASH_BITS);
}

/* zlib-wrapped deflate of data[0 .. len) in one malloc'ed buffer (stb frees
 * it with STBIW_FREE), or NULL when out of memory or too large for int. */
static unsigned char *zlib_compress(const unsigned char *data, int len_i, int *out_len)
{
    size_t len = (len_i > 0) ? (size_t)len_i : 0;
    size_t nblocks = (len + 65534u) / 65535u;
    size_t stored = len + (5u * ((nblocks == 0) ? 1u : nblocks));
    size_t fixed = ((9u * len) + 17u) / 8u;
    size_t cap = 2u + ((stored > fixed) ? stored : fixed) + 4u;
    unsigned char *out = NULL;
    int32_t *head = NULL;
    bitw w;
    size_t i = 0;
    uint32_t s1 = 1, s2 = 0;

    *out_len = 0;
    if (len > (size_t)(INT_MAX / 2)) {
        return NULL;
    }
    out = (unsigned char *)malloc(cap);
    head = (int32_t *)malloc(sizeof(int32_t) << HASH_BITS);
    if (out == NULL || head == NULL) {
        free(out);
        free(head);
        return NULL;
    }
    for (i = 0; i < ((size_t)1 << HASH_BITS); i++) {
        head[i] = -1;
    }
    out[0] = 0x78; /* CM = 8 (deflate), CINFO = 7 (32K window) */
    out[1] = 0x01; /* FLEVEL 0, FCHECK making 0x7801 a multiple of 31 */
    w.p = out;
    w.n = 2;
    w.bb = 0;
    w.bc = 0;
    put_bits(&w, 1, 1); /* BFINAL */
    put_bits(&w, 1, 2); /* BTYPE = 01, fixed Huffman */
    i = 0;
    while (i < len) {
        unsigned best = 0;
        size_t dist = 0;
        if (i + 3 <= len) {
            uint32_t h = hash3(data + i);
            int32_t c = head[h];
            head[h] = (int32_t)i;
            if (c >= 0 && i - (size_t)c <= WINDOW) {
                size_t lim = len - i;
                size_t k = 0;
                if (lim > MAX_MATCH) {
                    lim = MAX_MATCH;
                }
                while (k < lim && data[(size_t)c + k] == data[i + k]) {
                    k++;
                }
                if (k >= 3) {
                    best = (unsigned)k;
                    dist = i - (size_t)c;
                }
            }
        }
        if (best >= 3) {
            size_t j = 0;
            put_match(&w, best, (unsigned)dist);
            /* Index the positions inside the match too (better matches
             * later); each costs one hash, no search. */
            for (j = i + 1; j < i + best && j + 3 <= len; j++) {
                head[hash3(data + j)] = (int32_t)j;
            }
            i += best;
        } else {
            put_litlen(&w, data[i]);
            i++;
        }
    }
    put_litlen(&w, 256); /* end of block */
    if (w.bc > 0) {
        put_bits(&w, 0, 8 - w.bc);
    }
    free(head);
    if (w.n - 2u > stored) {
        /* Incompressible: stored blocks (RFC 1951 3.2.4) instead. */
        size_t pos = 0;
        w.n = 2;
        do {
            size_t bl = len - pos;
            if (bl > 65535u) {
                bl = 65535u;
            }
            out[w.n++] = (unsigned char)((pos + bl == len) ? 1 : 0);
            out[w.n++] = (unsigned char)(bl & 0xffu);
            out[w.n++] = (unsigned char)(bl >> 8);
            out[w.n++] = (unsigned char)(~bl & 0xffu);
            out[w.n++] = (unsigned char)((~bl >> 8) & 0xffu);
            if (bl > 0) {
                memcpy(out + w.n, data + pos, bl);
            }
            w.n += bl;
            pos += bl;
        } while (pos < len);
    }
    /* Adler-32 (RFC 1950 section 9), big-endian. 5552 keeps s2 < 2^32. */
    i = 0;
    while (i < len) {
        size_t end = (len - i > 5552u) ? i + 5552u : len;
        for (; i < end; i++) {
            s1 += data[i];
            s2 += s1;
        }
        s1 %= 65521u;
        s2 %= 65521u;
    }
    out[w.n++] = (unsigned char)(s2 >> 8);
    out[w.n++] = (unsigned char)(s2 & 0xffu);
    out[w.n++] = (unsigned char)(s1 >> 8);
    out[w.n++] = (unsigned char)(s1 & 0xffu);
    *out_len = (int)w.n;
    return out;
}

/* stb's HDR writer (compiled out by STBI_WRITE_NO_STDIO in 1.16, but that
 * is stb's business) calls frexp; this keeps any such call out of libm. */
static GR_UNUSED double stb_frexp(double x, int *e)
{
    union {
        uint64_t u;
        double d;
    } b;
    int ex = 0;
    b.d = x;
    *e = 0;
    if (x == 0.0 || x != x || x - x != 0.0) {
        return x;
    }
    if (((b.u >> 52) & 0x7ffu) == 0) { /* subnormal: scale up by 2^64 */
        b.d = x * 18446744073709551616.0;
        ex = -64;
    }
    ex += (int)((b.u >> 52) & 0x7ffu) - 1022;
    b.u = (b.u & ~((uint64_t)0x7ff << 52)) | ((uint64_t)1022 << 52);
    *e = ex;
    return b.d;
}

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#define STBI_WRITE_NO_STDIO
#define STBIW_ASSERT(x) ((void)0)
#define STBIW_MALLOC(sz) malloc(sz)
#define STBIW_REALLOC(p, sz) realloc(p, sz)
#define STBIW_FREE(p) free(p)
#define STBIW_ZLIB_COMPRESS(d, n, outn, q) ((void)(q), zlib_compress((d), (n), (outn)))
/* math.h first, so that its own declaration of frexp is not renamed; stb's
 * later #include <math.h> is then a no-op. */
#include <math.h>
#define frexp(x, e) stb_frexp((x), (e))

#if defined(__clang__)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wunused-function"
#pragma clang diagnostic ignored "-Wunused-variable"
#pragma clang diagnostic ignored "-Wunused-parameter"
#pragma clang diagnostic ignored "-Wsign-compare"
#pragma clang diagnostic ignored "-Wmissing-prototypes"
#pragma clang diagnostic ignored "-Wdouble-promotion"
#pragma clang diagnostic ignored "-Wshadow"
#pragma clang diagnostic ignored "-Wcast-qual"
#pragma clang diagnostic ignored "-Wimplicit-fallthrough"
#elif defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wunused-variable"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-prototypes"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#endif
#include <stb/stb_image_write.h>
#if defined(__clang__)
#pragma clang diagnostic pop
#elif defined(__GNUC__)
#pragma GCC diagnostic pop
/* gcc reports "declared static but never defined" for the compiled-out HDR
 * writer's prototype at the end of the file, outside the push/pop, so that
 * one warning stays off for the (short) rest of this file. */
#pragma GCC diagnostic ignored "-Wunused-function"
#endif

typedef struct png_sink {
    const gr_allocator *a;
    unsigned char *buf;
    size_t size, cap;
    int failed;
} png_sink;

/* stb's output callback: appends to a buffer grown through the caller's
 * allocator. */
static void png_write(void *ctx, void *data, int n)
{
    png_sink *s = (png_sink *)ctx;
    size_t add = (n > 0) ? (size_t)n : 0;
    if (s->failed || add == 0) {
        return;
    }
    if (add > SIZE_MAX - s->size) {
        s->failed = 1;
        return;
    }
    if (s->size + add > s->cap) {
        size_t ncap = s->size + add;
        unsigned char *nb = NULL;
        if (s->cap != 0 && ncap - s->cap < s->cap && s->cap <= SIZE_MAX / 2u) {
            ncap = s->cap * 2u;
        }
        nb = (unsigned char *)gr__realloc(s->a, s->buf, s->cap, ncap);
        if (nb == NULL) {
            s->failed = 1;
            return;
        }
        s->buf = nb;
        s->cap = ncap;
    }
    memcpy(s->buf + s->size, data, add);
    s->size += add;
}

int gr_png_available(void)
{
    return 1;
}

/* rgb (w x h x 3 bytes, rows top to bottom) as PNG through stb. */
static gr_status png_of_rgb8(int width, int height, const uint8_t *rgb, const gr_allocator *a,
                             unsigned char **out, size_t *size, gr_error *err)
{
    png_sink sink;
    int ok = 0;
    /* stb works in int: the filtered rows, (3 w + 1) h bytes, and their
     * compressed form must fit with room to spare. */
    if ((size_t)height > (size_t)(INT_MAX / 4) / ((size_t)width * 3u + 1u)) {
        return gr_error_set(err, GR_ERANGE, "image: %dx%d is too large for PNG output", width,
                            height);
    }
    sink.a = a;
    sink.buf = NULL;
    sink.size = 0;
    sink.cap = 0;
    sink.failed = 0;
    ok = stbi_write_png_to_func(png_write, &sink, width, height, 3, rgb, width * 3);
    if (!ok || sink.failed || sink.size == 0) {
        gr__free(a, sink.buf, sink.cap);
        return gr_error_set(err, GR_ENOMEM, "image: out of memory encoding PNG");
    }
    if (sink.cap != sink.size) {
        /* Shrink so the documented free size (*size) is exact. */
        unsigned char *nb = (unsigned char *)gr__realloc(a, sink.buf, sink.cap, sink.size);
        if (nb == NULL) {
            gr__free(a, sink.buf, sink.cap);
            return gr_error_set(err, GR_ENOMEM, "image: out of memory encoding PNG");
        }
        sink.buf = nb;
    }
    *out = sink.buf;
    *size = sink.size;
    return GR_OK;
}

gr_status gr_png_encode_tone(const gr_image *img, float exposure_stops, gr_tone tone,
                             const gr_allocator *a, unsigned char **out, size_t *size,
                             gr_error *err)
{
    size_t n = 0;
    uint8_t *px = NULL;
    gr_status st = GR_OK;

    *out = NULL;
    *size = 0;
    st = check_image(img, &n, err);
    if (st != GR_OK) {
        return st;
    }
    if ((size_t)img->height > (size_t)(INT_MAX / 4) / ((size_t)img->width * 3u + 1u)) {
        return gr_error_set(err, GR_ERANGE, "image: %dx%d is too large for PNG output",
                            img->width, img->height);
    }
    px = (uint8_t *)malloc(n);
    if (px == NULL) {
        return gr_error_set(err, GR_ENOMEM, "image: out of memory encoding PNG");
    }
    gr_image_to_srgb8_tone(img, exposure_stops, tone, px);
    st = png_of_rgb8(img->width, img->height, px, a, out, size, err);
    free(px);
    return st;
}

gr_status gr_png_encode_rgb8(int width, int height, const uint8_t *rgb, const gr_allocator *a,
                             unsigned char **out, size_t *size, gr_error *err)
{
    *out = NULL;
    *size = 0;
    if (rgb == NULL || width < 1 || height < 1) {
        return gr_error_set(err, GR_EINVAL, "image: no pixels, or size %dx%d", width, height);
    }
    return png_of_rgb8(width, height, rgb, a, out, size, err);
}

#else /* !GR_PNG */

int gr_png_available(void)
{
    return 0;
}

gr_status gr_png_encode_tone(const gr_image *img, float exposure_stops, gr_tone tone,
                             const gr_allocator *a, unsigned char **out, size_t *size,
                             gr_error *err)
{
    (void)img;
    (void)exposure_stops;
    (void)tone;
    (void)a;
    *out = NULL;
    *size = 0;
    return gr_error_set(err, GR_EINVAL, NO_PNG_MSG);
}

gr_status gr_png_encode_rgb8(int width, int height, const uint8_t *rgb, const gr_allocator *a,
                             unsigned char **out, size_t *size, gr_error *err)
{
    (void)width;
    (void)height;
    (void)rgb;
    (void)a;
    *out = NULL;
    *size = 0;
    return gr_error_set(err, GR_EINVAL, NO_PNG_MSG);
}

#endif /* GR_PNG */

size_t gr_ppm_header(int width, int height, char head[64])
{
    return header(head, "P6", width, height, "255");
}

gr_status gr_png_encode(const gr_image *img, float exposure_stops, const gr_allocator *a,
                        unsigned char **out, size_t *size, gr_error *err)
{
    return gr_png_encode_tone(img, exposure_stops, GR_TONE_CLAMP, a, out, size, err);
}

/* ---- by extension -------------------------------------------------------- */

static int ext_is(const char *ext, const char *want)
{
    size_t i = 0;
    for (i = 0; want[i] != '\0'; i++) {
        char c = ext[i];
        if (c >= 'A' && c <= 'Z') {
            c = (char)(c - 'A' + 'a');
        }
        if (c != want[i]) {
            return 0;
        }
    }
    return ext[i] == '\0';
}

gr_status gr_image_write_tone(const char *path, const gr_image *img, float exposure_stops,
                              gr_tone tone, gr_error *err)
{
    const char *ext = NULL, *p = NULL;
    unsigned char *buf = NULL;
    size_t size = 0;
    gr_status st = GR_OK;

    if (path == NULL || path[0] == '\0') {
        return gr_error_set(err, GR_EINVAL, "image: no output path");
    }
    /* The extension: from the last '.' after the last '/'. */
    for (p = path; *p != '\0'; p++) {
        if (*p == '/') {
            ext = NULL;
        } else if (*p == '.') {
            ext = p;
        }
    }
    if (ext == NULL) {
        return gr_error_set(err, GR_EINVAL,
                            "%s: no image format extension (use .png, .ppm or .pfm)", path);
    }
    if (ext_is(ext, ".ppm")) {
        st = gr_ppm_encode_tone(img, exposure_stops, tone, NULL, &buf, &size, err);
    } else if (ext_is(ext, ".pfm")) {
        st = gr_pfm_encode(img, NULL, &buf, &size, err);
    } else if (ext_is(ext, ".png")) {
        if (!gr_png_available()) {
            return gr_error_set(err, GR_EINVAL, "%s: " NO_PNG_MSG, path);
        }
        st = gr_png_encode_tone(img, exposure_stops, tone, NULL, &buf, &size, err);
    } else {
        char shown[24];
        size_t n = strlen(ext);
        if (n >= sizeof shown) {
            n = sizeof shown - 4;
            memcpy(shown, ext, n);
            memcpy(shown + n, "...", 4);
        } else {
            memcpy(shown, ext, n + 1);
        }
        return gr_error_set(err, GR_EINVAL, "%s: unknown image format '%s' (use .png, .ppm or .pfm)",
                            path, shown);
    }
    if (st != GR_OK) {
        /* The encoders name "image:"; say which file it was for. */
        if (err != NULL && strncmp(err->msg, "image: ", 7) == 0) {
            char tmp[sizeof err->msg];
            memcpy(tmp, err->msg + 7, sizeof tmp - 7);
            tmp[sizeof tmp - 8] = '\0';
            gr_error_set(err, st, "%s: %s", path, tmp);
        }
        return st;
    }
    st = gr_write_file_atomic(path, buf, size, err);
    gr__free(NULL, buf, size);
    return st;
}

gr_status gr_image_write(const char *path, const gr_image *img, float exposure_stops,
                         gr_error *err)
{
    return gr_image_write_tone(path, img, exposure_stops, GR_TONE_CLAMP, err);
}

gr_status gr_image_write_rgb8(const char *path, const uint8_t *rgb, int width, int height,
                              gr_error *err)
{
    const char *ext = NULL, *p = NULL;
    unsigned char *buf = NULL;
    size_t size = 0, n = 0;
    gr_status st = GR_OK;
    if (path == NULL || path[0] == '\0' || rgb == NULL) {
        return gr_error_set(err, GR_EINVAL, "image: no output path or pixels");
    }
    if (width < 1 || height < 1 || (size_t)width > SIZE_MAX / 3u / (size_t)height) {
        return gr_error_set(err, GR_EINVAL, "%s: image size %dx%d", path, width, height);
    }
    n = (size_t)width * (size_t)height * 3u;
    for (p = path; *p != '\0'; p++) {
        if (*p == '/') {
            ext = NULL;
        } else if (*p == '.') {
            ext = p;
        }
    }
    if (ext != NULL && ext_is(ext, ".ppm")) {
        char head[64];
        size_t hl = header(head, "P6", width, height, "255");
        size = hl + n;
        buf = (unsigned char *)gr__alloc(NULL, size);
        if (buf == NULL) {
            return gr_error_set(err, GR_ENOMEM, "%s: out of memory encoding PPM", path);
        }
        memcpy(buf, head, hl);
        memcpy(buf + hl, rgb, n);
    } else if (ext != NULL && ext_is(ext, ".png")) {
        st = gr_png_encode_rgb8(width, height, rgb, NULL, &buf, &size, err);
        if (st != GR_OK) {
            char tmp[sizeof err->msg];
            memcpy(tmp, err->msg, sizeof tmp);
            tmp[sizeof tmp - 1] = '\0';
            return gr_error_set(err, st, "%s: %s", path,
                                (strncmp(tmp, "image: ", 7) == 0) ? tmp + 7 : tmp);
        }
    } else {
        return gr_error_set(err, GR_EINVAL, "%s: 8-bit output is .png or .ppm", path);
    }
    st = gr_write_file_atomic(path, buf, size, err);
    gr__free(NULL, buf, size);
    return st;
}
