/*
 * test_image_write.c - the image encoders and gr_image_write: exact PPM and
 * PFM bytes for tiny images, PNG decoded back (with Debian's stb_image.h,
 * test-only) to the PPM's pixels with every chunk CRC and the zlib Adler-32
 * checked, extension handling, and atomic writes (a failed write leaves no
 * file, no temporary, and an existing file untouched).
 * PNG tests are skipped, with a message, when GR_PNG is 0.
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "grotto/io.h"
#include "gr_test.h"

#ifndef GR_PNG
#define GR_PNG 0
#endif

#if GR_PNG
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_NO_STDIO
#if defined(__clang__)
#pragma clang diagnostic push
#pragma clang diagnostic ignored "-Wunused-function"
#pragma clang diagnostic ignored "-Wdouble-promotion"
#pragma clang diagnostic ignored "-Wshadow"
#pragma clang diagnostic ignored "-Wsign-compare"
#else
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wsign-compare"
#endif
#include <stb/stb_image.h>
#if defined(__clang__)
#pragma clang diagnostic pop
#else
#pragma GCC diagnostic pop
#endif
#endif

/* No "*.tmp-*" file in the directory. */
static void assert_no_temporaries(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e = NULL;
    assert_non_null(d);
    while ((e = readdir(d)) != NULL) {
        if (strstr(e->d_name, ".tmp-") != NULL) {
            fail_msg("temporary file left behind: %s", e->d_name);
        }
    }
    closedir(d);
}

/* A 2 x 2 image of known tone-mapped values. */
static float tiny_px[12] = {0.0f, 0.5f, 1.0f, 0.25f, 2.0f, NAN, -1.0f, 0.125f, 1e-4f, INFINITY, 0.0f, 0.5f};

static gr_image tiny(void)
{
    gr_image img;
    img.width = 2;
    img.height = 2;
    img.rgb = tiny_px;
    return img;
}

static void test_ppm_bytes(void **state)
{
    gr_image img = tiny();
    unsigned char *out = NULL;
    size_t n = 0;
    gr_error err;
    static const unsigned char want[] = "P6\n2 2\n255\n"
                                        "\x00\xbc\xff" "\x89\xff\x00"
                                        "\x00\x63\x00" "\xff\x00\xbc";
    (void)state;
    assert_int_equal(gr_ppm_encode(&img, 0.0f, NULL, &out, &n, &err), GR_OK);
    assert_int_equal(n, sizeof want - 1);
    assert_memory_equal(out, want, n);
    free(out);
    /* +1 stop: 0.25 -> 0.5 -> 188. */
    assert_int_equal(gr_ppm_encode(&img, 1.0f, NULL, &out, &n, &err), GR_OK);
    assert_int_equal(out[11 + 3], 188);
    assert_int_equal(out[11 + 1], 255);
    free(out);
}

/* The tone variants: clamp is the plain encoder to the byte; filmic keeps
 * 2.0 and 1.0 (at +0 stops) apart instead of both white; every format
 * written by extension with filmic is its encoder's bytes, and PFM is the
 * same whatever the exposure and the tone. */
static void test_tone_encoders(void **state)
{
    gr_image img = tiny();
    unsigned char *a = NULL, *b = NULL;
    size_t an = 0, bn = 0;
    gr_error err;
    char path[128];
    static const char *ext[] = {"ppm", "pfm", "png"};
    int i = 0;
    (void)state;
    assert_int_equal(gr_ppm_encode(&img, 0.5f, NULL, &a, &an, &err), GR_OK);
    assert_int_equal(gr_ppm_encode_tone(&img, 0.5f, GR_TONE_CLAMP, NULL, &b, &bn, &err), GR_OK);
    assert_int_equal(an, bn);
    assert_memory_equal(a, b, an);
    free(b);
    assert_int_equal(gr_ppm_encode_tone(&img, 0.0f, GR_TONE_FILMIC, NULL, &b, &bn, &err), GR_OK);
    assert_int_equal(bn, an);
    assert_int_equal(b[11 + 2], 225); /* 1.0 */
    assert_int_equal(b[11 + 4], 241); /* 2.0 */
    assert_int_equal(b[11 + 9], 255); /* +inf */
    assert_int_equal(b[11 + 1], 188); /* 0.5: the knee, as clamp */
    free(a);
    free(b);
    assert_int_equal(gr_ppm_encode_tone(NULL, 0.0f, GR_TONE_FILMIC, NULL, &b, &bn, &err),
                     GR_EINVAL);
    for (i = 0; i < 3; i++) {
        if (i == 2 && !gr_png_available()) {
            continue;
        }
        snprintf(path, sizeof path, "%s/tone.%s", gr_test_tmpdir(), ext[i]);
        assert_int_equal(gr_image_write_tone(path, &img, 1.5f, GR_TONE_FILMIC, &err), GR_OK);
        a = gr_test_read_file(path, &an);
        assert_non_null(a);
        if (i == 0) {
            assert_int_equal(gr_ppm_encode_tone(&img, 1.5f, GR_TONE_FILMIC, NULL, &b, &bn, &err),
                             GR_OK);
        } else if (i == 1) {
            assert_int_equal(gr_pfm_encode(&img, NULL, &b, &bn, &err), GR_OK);
        } else {
            assert_int_equal(gr_png_encode_tone(&img, 1.5f, GR_TONE_FILMIC, NULL, &b, &bn, &err),
                             GR_OK);
        }
        assert_int_equal(an, bn);
        assert_memory_equal(a, b, an);
        free(a);
        free(b);
    }
    assert_no_temporaries(gr_test_tmpdir());
}

static void test_pfm_bytes(void **state)
{
    float px[6] = {1.0f, -2.0f, 0.5f, 3.0f, 0.0f, 1e-3f};
    gr_image img;
    unsigned char *out = NULL;
    size_t n = 0;
    gr_error err;
    static const unsigned char want[] = "PF\n1 2\n-1\n"
                                        "\x00\x00\x40\x40" "\x00\x00\x00\x00" "\x6f\x12\x83\x3a"
                                        "\x00\x00\x80\x3f" "\x00\x00\x00\xc0" "\x00\x00\x00\x3f";
    (void)state;
    img.width = 1;
    img.height = 2;
    img.rgb = px;
    assert_int_equal(gr_pfm_encode(&img, NULL, &out, &n, &err), GR_OK);
    assert_int_equal(n, sizeof want - 1);
    assert_memory_equal(out, want, n);
    free(out);
    /* NaN and infinity are written as they are: PFM is the raw radiance. */
    img = tiny();
    assert_int_equal(gr_pfm_encode(&img, NULL, &out, &n, &err), GR_OK);
    assert_int_equal(n, 10 + 48);
    {
        float f = 0.0f;
        /* The top row is last in the file: its pixel 1, blue. */
        memcpy(&f, out + 10 + 24 + 12 + 8, 4);
        assert_true(isnan(f));
        memcpy(&f, out + 10 + 12, 4); /* bottom row, pixel 1, red */
        assert_true(isinf(f));
    }
    free(out);
}

static void test_bad_images(void **state)
{
    gr_image img = tiny();
    unsigned char *out = (unsigned char *)&img;
    size_t n = 7;
    gr_error err;
    (void)state;
    img.width = 0;
    assert_int_equal(gr_ppm_encode(&img, 0.0f, NULL, &out, &n, &err), GR_EINVAL);
    assert_null(out);
    assert_int_equal(n, 0);
    assert_string_equal(err.msg, "image: size 0x2 (each must be >= 1)");
    img.width = 2;
    img.rgb = NULL;
    assert_int_equal(gr_pfm_encode(&img, NULL, &out, &n, &err), GR_EINVAL);
    assert_string_equal(err.msg, "image: no pixels");
    assert_int_equal(gr_ppm_encode(NULL, 0.0f, NULL, &out, &n, NULL), GR_EINVAL);
}

/* ---- PNG ----------------------------------------------------------------------- */

#if GR_PNG
static uint32_t crc32_ref(const unsigned char *d, size_t n)
{
    uint32_t c = 0xffffffffu;
    size_t i = 0;
    int k = 0;
    for (i = 0; i < n; i++) {
        c ^= d[i];
        for (k = 0; k < 8; k++) {
            c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
        }
    }
    return ~c;
}

static uint32_t be32(const unsigned char *p)
{
    return ((uint32_t)p[0] << 24) | ((uint32_t)p[1] << 16) | ((uint32_t)p[2] << 8) | p[3];
}

/* Walks the chunks checking every CRC; checks the zlib stream's Adler-32
 * against its inflated contents; decodes and compares with want (RGB). */
static void check_png(const unsigned char *png, size_t n, int w, int h, const unsigned char *want)
{
    size_t pos = 8;
    unsigned char *z = NULL;
    size_t zn = 0;
    int iw = 0, ih = 0, comp = 0;
    unsigned char *px = NULL;
    assert_true(n > 8);
    assert_memory_equal(png, "\x89PNG\r\n\x1a\n", 8);
    z = (unsigned char *)malloc(n);
    assert_non_null(z);
    while (pos + 12 <= n) {
        uint32_t len = be32(png + pos);
        assert_true(pos + 12 + len <= n);
        assert_int_equal(crc32_ref(png + pos + 4, len + 4), be32(png + pos + 8 + len));
        if (memcmp(png + pos + 4, "IDAT", 4) == 0) {
            memcpy(z + zn, png + pos + 8, len);
            zn += len;
        }
        if (memcmp(png + pos + 4, "IEND", 4) == 0) {
            assert_int_equal(pos + 12, n);
        }
        pos += 12 + len;
    }
    assert_int_equal(pos, n);
    assert_true(zn > 6);
    assert_int_equal(((z[0] << 8) | z[1]) % 31, 0);
    {
        int out_len = 0;
        char *raw = stbi_zlib_decode_malloc((const char *)z, (int)zn, &out_len);
        uint32_t s1 = 1, s2 = 0;
        int i = 0;
        assert_non_null(raw);
        assert_int_equal(out_len, (3 * w + 1) * h);
        for (i = 0; i < out_len; i++) {
            s1 = (s1 + (unsigned char)raw[i]) % 65521u;
            s2 = (s2 + s1) % 65521u;
        }
        assert_int_equal((s2 << 16) | s1, be32(z + zn - 4));
        free(raw);
    }
    free(z);
    px = stbi_load_from_memory(png, (int)n, &iw, &ih, &comp, 3);
    assert_non_null(px);
    assert_int_equal(iw, w);
    assert_int_equal(ih, h);
    assert_int_equal(comp, 3);
    assert_memory_equal(px, want, (size_t)w * (size_t)h * 3);
    stbi_image_free(px);
}

static void png_matches_ppm(const gr_image *img, float stops)
{
    unsigned char *png = NULL, *ppm = NULL, *png2 = NULL;
    size_t pn = 0, qn = 0, pn2 = 0;
    gr_error err;
    assert_int_equal(gr_png_encode(img, stops, NULL, &png, &pn, &err), GR_OK);
    assert_int_equal(gr_ppm_encode(img, stops, NULL, &ppm, &qn, &err), GR_OK);
    check_png(png, pn, img->width, img->height, ppm + (qn - (size_t)img->width * (size_t)img->height * 3));
    /* Deterministic: the same bytes again. */
    assert_int_equal(gr_png_encode(img, stops, NULL, &png2, &pn2, &err), GR_OK);
    assert_int_equal(pn2, pn);
    assert_memory_equal(png2, png, pn);
    free(png);
    free(png2);
    free(ppm);
}
#endif

static void test_png_round_trip(void **state)
{
    (void)state;
#if GR_PNG
    {
        gr_image img = tiny();
        static float big[3 * 97 * 61];
        static float noise[3 * 160 * 160];
        uint64_t h = 1;
        int i = 0, x = 0, y = 0;
        assert_int_equal(gr_png_available(), 1);
        png_matches_ppm(&img, 0.0f);
        png_matches_ppm(&img, -1.5f);
        /* Smooth gradients and flat areas: the LZ77 path. */
        img.width = 97;
        img.height = 61;
        img.rgb = big;
        for (y = 0; y < 61; y++) {
            for (x = 0; x < 97; x++) {
                float *p = big + ((size_t)y * 97 + (size_t)x) * 3;
                p[0] = (float)x / 96.0f;
                p[1] = (y < 30) ? 0.25f : (float)y / 60.0f;
                p[2] = ((x / 8 + y / 8) % 2) ? 0.8f : 0.05f;
            }
        }
        png_matches_ppm(&img, 0.0f);
        /* Noise: incompressible, stored blocks (more than one: > 64 KiB). */
        img.width = 160;
        img.height = 160;
        img.rgb = noise;
        for (i = 0; i < 3 * 160 * 160; i++) {
            h = h * 6364136223846793005ULL + 1442695040888963407ULL;
            noise[i] = (float)(h >> 40) / 16777216.0f;
        }
        png_matches_ppm(&img, 0.0f);
        /* One pixel. */
        img.width = 1;
        img.height = 1;
        png_matches_ppm(&img, 0.0f);
    }
#else
    print_message("PNG output not compiled in (GR_PNG=0): skipping the PNG round trip\n");
    skip();
#endif
}

/* An allocator that always fails: the PNG's output buffer cannot be made. */
static void *failing_realloc(void *ud, void *p, size_t old_size, size_t new_size)
{
    (void)ud;
    (void)old_size;
    if (new_size == 0) {
        free(p);
    }
    return NULL;
}

static void test_png_errors(void **state)
{
    gr_image img = tiny();
    unsigned char *out = NULL;
    size_t n = 0;
    gr_error err;
    gr_allocator a;
    (void)state;
    a.realloc = failing_realloc;
    a.ud = NULL;
#if GR_PNG
    assert_int_equal(gr_png_encode(&img, 0.0f, &a, &out, &n, &err), GR_ENOMEM);
    assert_null(out);
    assert_int_equal(n, 0);
    assert_string_equal(err.msg, "image: out of memory encoding PNG");
    img.width = 30000;
    img.height = 30000;
    assert_int_equal(gr_png_encode(&img, 0.0f, NULL, &out, &n, &err), GR_ERANGE);
    assert_string_equal(err.msg, "image: 30000x30000 is too large for PNG output");
#else
    assert_int_equal(gr_png_available(), 0);
    assert_int_equal(gr_png_encode(&img, 0.0f, &a, &out, &n, &err), GR_EINVAL);
    assert_string_equal(err.msg, "PNG output needs stb_image_write (Debian package libstb-dev); "
                                 "write .ppm or .pfm instead");
    {
        char path[128];
        char want[256];
        snprintf(path, sizeof path, "%s/out.png", gr_test_tmpdir());
        assert_int_equal(gr_image_write(path, &img, 0.0f, &err), GR_EINVAL);
        snprintf(want, sizeof want,
                 "%s: PNG output needs stb_image_write (Debian package libstb-dev); write .ppm or "
                 ".pfm instead",
                 path);
        assert_string_equal(err.msg, want);
        assert_int_equal(access(path, F_OK), -1);
    }
#endif
    assert_int_equal(gr_ppm_encode(&img, 0.0f, &a, &out, &n, &err), GR_ENOMEM);
    assert_null(out);
    assert_int_equal(gr_pfm_encode(&img, &a, &out, &n, &err), GR_ENOMEM);
}

/* ---- gr_image_write --------------------------------------------------------- */

static void test_write_by_extension(void **state)
{
    gr_image img = tiny();
    gr_error err;
    char path[128];
    unsigned char *got = NULL, *want = NULL;
    size_t gn = 0, wn = 0;
    static const char *ext[] = {"ppm", "PFM", "Ppm", "pfm", "png", "PNG"};
    int i = 0;
    (void)state;
    for (i = 0; i < 6; i++) {
        int is_png = (ext[i][1] == 'n' || ext[i][1] == 'N');
        if (is_png && !gr_png_available()) {
            continue;
        }
        snprintf(path, sizeof path, "%s/out.%s", gr_test_tmpdir(), ext[i]);
        assert_int_equal(gr_image_write(path, &img, 0.5f, &err), GR_OK);
        got = gr_test_read_file(path, &gn);
        assert_non_null(got);
        if (ext[i][1] == 'p' || ext[i][1] == 'P') {
            assert_int_equal(gr_ppm_encode(&img, 0.5f, NULL, &want, &wn, &err), GR_OK);
        } else if (ext[i][1] == 'f' || ext[i][1] == 'F') {
            assert_int_equal(gr_pfm_encode(&img, NULL, &want, &wn, &err), GR_OK);
        } else {
            assert_int_equal(gr_png_encode(&img, 0.5f, NULL, &want, &wn, &err), GR_OK);
        }
        assert_int_equal(gn, wn);
        assert_memory_equal(got, want, gn);
        free(got);
        free(want);
    }
    assert_no_temporaries(gr_test_tmpdir());

    snprintf(path, sizeof path, "%s/out.jpg", gr_test_tmpdir());
    assert_int_equal(gr_image_write(path, &img, 0.0f, &err), GR_EINVAL);
    {
        char w[256];
        snprintf(w, sizeof w, "%s: unknown image format '.jpg' (use .png, .ppm or .pfm)", path);
        assert_string_equal(err.msg, w);
    }
    assert_int_equal(access(path, F_OK), -1);
    assert_int_equal(gr_image_write("out.d/image", &img, 0.0f, &err), GR_EINVAL);
    assert_string_equal(err.msg, "out.d/image: no image format extension (use .png, .ppm or .pfm)");
    assert_int_equal(gr_image_write("x.ppm.bak", &img, 0.0f, &err), GR_EINVAL);
    assert_string_equal(err.msg, "x.ppm.bak: unknown image format '.bak' (use .png, .ppm or .pfm)");
    img.height = -3;
    snprintf(path, sizeof path, "%s/bad.ppm", gr_test_tmpdir());
    assert_int_equal(gr_image_write(path, &img, 0.0f, &err), GR_EINVAL);
    {
        char w[256];
        snprintf(w, sizeof w, "%s: size 2x-3 (each must be >= 1)", path);
        assert_string_equal(err.msg, w);
    }
    assert_int_equal(access(path, F_OK), -1);
}

static void test_atomic_failures(void **state)
{
    gr_image img = tiny();
    gr_error err;
    char path[128], sub[128];
    unsigned char *got = NULL;
    size_t gn = 0;
    FILE *f = NULL;
    struct stat st;
    (void)state;
    /* A directory that does not exist: GR_EIO, nothing created. */
    snprintf(path, sizeof path, "%s/no/such/dir/out.ppm", gr_test_tmpdir());
    assert_int_equal(gr_image_write(path, &img, 0.0f, &err), GR_EIO);
    assert_non_null(strstr(err.msg, "out.ppm"));
    snprintf(sub, sizeof sub, "%s/no", gr_test_tmpdir());
    assert_int_equal(access(sub, F_OK), -1);

    /* An existing file stays as it was when the new image is refused. */
    snprintf(path, sizeof path, "%s/keep.ppm", gr_test_tmpdir());
    f = fopen(path, "wb");
    assert_non_null(f);
    fputs("old contents", f);
    fclose(f);
    img.width = 0;
    assert_int_equal(gr_image_write(path, &img, 0.0f, &err), GR_EINVAL);
    got = gr_test_read_file(path, &gn);
    assert_int_equal(gn, 12);
    assert_memory_equal(got, "old contents", 12);
    free(got);

    /* The rename itself fails (the target is a directory): the temporary
     * file, already written, is removed again and the directory kept. */
    img.width = 2;
    snprintf(path, sizeof path, "%s/isdir.pfm", gr_test_tmpdir());
    assert_int_equal(mkdir(path, 0755), 0);
    assert_int_equal(gr_image_write(path, &img, 0.0f, &err), GR_EIO);
    assert_int_equal(stat(path, &st), 0);
    assert_true(S_ISDIR(st.st_mode));
    assert_no_temporaries(gr_test_tmpdir());

    /* Success replaces the old file. */
    snprintf(path, sizeof path, "%s/keep.ppm", gr_test_tmpdir());
    assert_int_equal(gr_image_write(path, &img, 0.0f, &err), GR_OK);
    got = gr_test_read_file(path, &gn);
    assert_int_equal(gn, 11 + 12);
    assert_memory_equal(got, "P6\n2 2\n255\n", 11);
    free(got);
    assert_no_temporaries(gr_test_tmpdir());
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ppm_bytes),
        cmocka_unit_test(test_tone_encoders),
        cmocka_unit_test(test_pfm_bytes),
        cmocka_unit_test(test_bad_images),
        cmocka_unit_test(test_png_round_trip),
        cmocka_unit_test(test_png_errors),
        cmocka_unit_test(test_write_by_extension),
        cmocka_unit_test(test_atomic_failures),
    };
    return cmocka_run_group_tests(tests, gr_test_tmpdir_setup, gr_test_tmpdir_teardown);
}
