/*
 * test_cache.c - the precompute cache file: the exact bytes of a small file
 * (built independently here, with a bitwise CRC-64), bit-exact round trips
 * through memory and through a file, every outcome with its message (stale
 * key or sections, truncation at every length, every byte and every bit
 * flipped, other versions, foreign files, non-finite floats, crafted
 * headers, a missing file), bad arguments, the key hashing helpers, and
 * atomic writes (no temporary left, an old file kept on failure).
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "grotto/io.h"
#include "gr_test.h"

#define KEY 0x0123456789abcdefULL
#define TAG_FLOR GR_CACHE_TAG('F', 'L', 'O', 'R')
#define TAG_VOLU GR_CACHE_TAG('V', 'O', 'L', 'U')
#define GUARD 4 /* floats past each read buffer that must stay untouched */

/* ---- helpers -------------------------------------------------------------------- */

static uint32_t bits(float x)
{
    uint32_t u = 0;
    memcpy(&u, &x, sizeof u);
    return u;
}

static float from_bits(uint32_t u)
{
    float x = 0.0f;
    memcpy(&x, &u, sizeof x);
    return x;
}

static void le32(unsigned char *p, uint32_t v)
{
    int i = 0;
    for (i = 0; i < 4; i++) {
        p[i] = (unsigned char)(v >> (8 * i));
    }
}

static void le64(unsigned char *p, uint64_t v)
{
    int i = 0;
    for (i = 0; i < 8; i++) {
        p[i] = (unsigned char)(v >> (8 * i));
    }
}

/* CRC-64/XZ bit by bit: an independent check of the library's table. */
static uint64_t crc_bitwise(const unsigned char *p, size_t n)
{
    uint64_t c = ~0ULL;
    size_t i = 0;
    int k = 0;
    for (i = 0; i < n; i++) {
        c ^= p[i];
        for (k = 0; k < 8; k++) {
            c = (c & 1u) ? ((c >> 1) ^ 0xc96c5795d7870f42ULL) : (c >> 1);
        }
    }
    return ~c;
}

/* The small cache of most tests: FLOR with 3 floats, VOLU with 5. */
static float flor[3] = {1.0f, -0.0f, 0.5f};
static float volu[5] = {3.25f, -2.0f, 1e-40f /* subnormal */, FLT_MAX, -FLT_MIN};

static void small_sections(gr_cache_section s[2])
{
    s[0].tag = TAG_FLOR;
    s[0].count = 3;
    s[0].data = flor;
    s[1].tag = TAG_VOLU;
    s[1].count = 5;
    s[1].data = volu;
}

/* Read-side sections with GUARD sentinel floats after each buffer. */
typedef struct readback {
    float a[3 + GUARD], b[5 + GUARD];
    gr_cache_section s[2];
} readback;

static void readback_init(readback *r)
{
    int i = 0;
    for (i = 0; i < 3 + GUARD; i++) {
        r->a[i] = 777.0f;
    }
    for (i = 0; i < 5 + GUARD; i++) {
        r->b[i] = 777.0f;
    }
    r->s[0].tag = TAG_FLOR;
    r->s[0].count = 3;
    r->s[0].data = r->a;
    r->s[1].tag = TAG_VOLU;
    r->s[1].count = 5;
    r->s[1].data = r->b;
}

static void assert_guards(const readback *r)
{
    int i = 0;
    for (i = 0; i < GUARD; i++) {
        assert_true(r->a[3 + i] == 777.0f);
        assert_true(r->b[5 + i] == 777.0f);
    }
}

/* The small cache encoded (malloc'ed, exactly sized). */
static unsigned char *small_encoded(size_t *n)
{
    gr_cache_section s[2];
    unsigned char *buf = NULL;
    gr_error err;
    small_sections(s);
    *n = gr_cache_encoded_size(s, 2);
    assert_int_equal(*n, 40 + 2 * 16 + 8 + 4 * 8 + 8);
    buf = malloc(*n);
    assert_non_null(buf);
    assert_int_equal(gr_cache_encode(KEY, s, 2, buf, *n, &err), GR_OK);
    return buf;
}

/* Recomputes both checksums of an encoded cache after a test edited it. */
static void refresh_crcs(unsigned char *d, size_t n)
{
    uint32_t nsec = (uint32_t)d[32] | ((uint32_t)d[33] << 8);
    size_t h = 40 + 16 * (size_t)nsec;
    le64(d + h, crc_bitwise(d, h));
    le64(d + n - 8, crc_bitwise(d, n - 8));
}

/* Parses d[0 .. n) (copied to an exactly sized block, so a sanitizer sees
 * any read past the end) into the small sections. */
static gr_status parse_small(const unsigned char *d, size_t n, uint64_t key, readback *r,
                             gr_cache_result *why, gr_error *err)
{
    unsigned char *copy = malloc(n > 0 ? n : 1);
    gr_status st = GR_OK;
    assert_non_null(copy);
    if (n > 0) {
        memcpy(copy, d, n);
    }
    readback_init(r);
    gr_error_clear(err);
    *why = (gr_cache_result)99;
    st = gr_cache_parse(copy, n, "cache.bin", key, r->s, 2, why, err);
    free(copy);
    assert_guards(r);
    if (st == GR_OK) {
        assert_int_equal(*why, GR_CACHE_OK);
    } else {
        assert_int_not_equal(*why, GR_CACHE_OK);
        assert_int_equal(err->code, st);
        assert_true(strncmp(err->msg, "cache.bin: ", 11) == 0);
        assert_null(strchr(err->msg, '\n'));
    }
    return st;
}

static void expect_parse(const unsigned char *d, size_t n, uint64_t key, gr_status st,
                         gr_cache_result why, const char *msg)
{
    readback r;
    gr_cache_result got = GR_CACHE_OK;
    gr_error err;
    assert_int_equal(parse_small(d, n, key, &r, &got, &err), st);
    assert_int_equal(got, why);
    if (msg != NULL) {
        assert_string_equal(err.msg, msg);
    }
}

static void path_in_tmp(char *out, size_t cap, const char *name)
{
    int k = snprintf(out, cap, "%s/%s", gr_test_tmpdir(), name);
    assert_true(k > 0 && (size_t)k < cap);
}

/* The names in the test directory, other than . and .., one per line. */
static void list_dir(char *out, size_t cap)
{
    DIR *d = opendir(gr_test_tmpdir());
    struct dirent *e = NULL;
    assert_non_null(d);
    out[0] = '\0';
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, "..") != 0) {
            assert_true(strlen(out) + strlen(e->d_name) + 2 < cap);
            strcat(out, e->d_name);
            strcat(out, "\n");
        }
    }
    closedir(d);
}

static void assert_no_temporaries(void)
{
    char names[4096];
    list_dir(names, sizeof names);
    if (strstr(names, ".tmp-") != NULL) {
        fail_msg("temporary file left behind:\n%s", names);
    }
}

/* ---- the format --------------------------------------------------------------------- */

static void test_crc64(void **state)
{
    unsigned char b[300];
    size_t i = 0;
    (void)state;
    assert_true(gr_cache_crc64(0, "123456789", 9) == 0x995dc9bbdf1939faULL);
    assert_true(gr_cache_crc64(0, "", 0) == 0);
    for (i = 0; i < sizeof b; i++) {
        b[i] = (unsigned char)((i * 37u) ^ (i >> 3));
    }
    assert_true(gr_cache_crc64(0, b, sizeof b) == crc_bitwise(b, sizeof b));
    /* Continuation: the CRC of a whole equals the CRC of its parts in turn. */
    assert_true(gr_cache_crc64(gr_cache_crc64(0, b, 123), b + 123, sizeof b - 123) ==
                crc_bitwise(b, sizeof b));
}

static void test_exact_bytes(void **state)
{
    unsigned char want[120];
    unsigned char *got = NULL;
    size_t n = 0, i = 0;
    (void)state;
    got = small_encoded(&n);
    assert_int_equal(n, sizeof want);
    memset(want, 0, sizeof want);
    memcpy(want, "\x89GRC\r\n\x1a\n", 8);
    le32(want + 8, 1);
    memcpy(want + 12, "\x04\x03\x02\x01", 4);
    le64(want + 16, KEY);
    le64(want + 24, sizeof want);
    le32(want + 32, 2);
    memcpy(want + 40, "FLOR", 4); /* GR_CACHE_TAG spells the tag in file order */
    le64(want + 48, 3);
    memcpy(want + 56, "VOLU", 4);
    le64(want + 64, 5);
    le64(want + 72, crc_bitwise(want, 72));
    for (i = 0; i < 3; i++) {
        le32(want + 80 + 4 * i, bits(flor[i]));
    }
    for (i = 0; i < 5; i++) {
        le32(want + 92 + 4 * i, bits(volu[i]));
    }
    le64(want + 112, crc_bitwise(want, 112));
    /* Spot-check the float bytes independently of bits(): 1.0f, then -0.0f. */
    assert_memory_equal(want + 80, "\x00\x00\x80\x3f\x00\x00\x00\x80", 8);
    assert_memory_equal(got, want, sizeof want);
    free(got);
}

static void test_encoded_size(void **state)
{
    gr_cache_section s[GR_CACHE_MAX_SECTIONS + 1];
    (void)state;
    memset(s, 0, sizeof s);
    assert_int_equal(gr_cache_encoded_size(NULL, 0), 56);
    assert_int_equal(gr_cache_encoded_size(s, 1), 72);
    assert_int_equal(gr_cache_encoded_size(s, GR_CACHE_MAX_SECTIONS), 56 + 16 * 64);
    assert_int_equal(gr_cache_encoded_size(s, GR_CACHE_MAX_SECTIONS + 1), 0);
    assert_int_equal(gr_cache_encoded_size(s, -1), 0);
    assert_int_equal(gr_cache_encoded_size(NULL, 1), 0);
    /* The float limit, and counts that would wrap a 64-bit sum. */
    s[0].count = GR_CACHE_MAX_FLOATS;
    if (sizeof(size_t) >= 8) {
        assert_true(gr_cache_encoded_size(s, 1) == (size_t)(72 + 4 * GR_CACHE_MAX_FLOATS));
    }
    s[1].count = 1;
    assert_int_equal(gr_cache_encoded_size(s, 2), 0);
    s[0].count = UINT64_MAX;
    s[1].count = 2;
    assert_int_equal(gr_cache_encoded_size(s, 2), 0);
    s[0].count = GR_CACHE_MAX_FLOATS - 1;
    s[1].count = UINT64_MAX;
    assert_int_equal(gr_cache_encoded_size(s, 2), 0);
}

/* ---- round trips ----------------------------------------------------------------------- */

static void test_round_trip_memory(void **state)
{
    unsigned char *d = NULL;
    size_t n = 0, i = 0;
    readback r;
    gr_cache_result why = GR_CACHE_ERROR;
    gr_error err;
    (void)state;
    d = small_encoded(&n);
    assert_int_equal(parse_small(d, n, KEY, &r, &why, &err), GR_OK);
    for (i = 0; i < 3; i++) {
        assert_true(bits(r.a[i]) == bits(flor[i]));
    }
    for (i = 0; i < 5; i++) {
        assert_true(bits(r.b[i]) == bits(volu[i]));
    }
    free(d);
}

static void test_round_trip_file(void **state)
{
    /* Sections larger than the reader's chunk, with every kind of finite
     * float bit pattern (random bits, non-finite ones replaced). */
    enum { NA = 5000, NB = 1, NC = 0, ND = 2049 };
    float *a = malloc(NA * sizeof *a), *b = malloc(NB * sizeof *b), *dd = malloc(ND * sizeof *dd);
    float *ra = malloc((NA + 1) * sizeof *ra), *rb = malloc((NB + 1) * sizeof *rb);
    float *rd = malloc((ND + 1) * sizeof *rd);
    gr_cache_section w[4], rs[4];
    char path[512];
    unsigned char *file = NULL, *mem = NULL;
    size_t fn = 0, mn = 0;
    gr_cache_result why = GR_CACHE_ERROR;
    gr_error err;
    int i = 0;
    (void)state;
    assert_true(a && b && dd && ra && rb && rd);
    gr_test_seed(6);
    for (i = 0; i < NA; i++) {
        uint32_t u = (uint32_t)(gr_test_rnd() * 65536.0f) | ((uint32_t)(gr_test_rnd() * 65536.0f) << 16);
        if ((u & 0x7f800000u) == 0x7f800000u) {
            u &= 0xbfffffffu;
        }
        a[i] = from_bits(u);
    }
    b[0] = -FLT_MAX;
    for (i = 0; i < ND; i++) {
        dd[i] = (float)i * 0.25f - 100.0f;
    }
    w[0].tag = GR_CACHE_TAG('A', 'A', 'A', 'A');
    w[0].count = NA;
    w[0].data = a;
    w[1].tag = GR_CACHE_TAG('B', 'B', 'B', 'B');
    w[1].count = NB;
    w[1].data = b;
    w[2].tag = GR_CACHE_TAG('C', 'C', 'C', 'C');
    w[2].count = NC;
    w[2].data = NULL; /* allowed: no floats */
    w[3].tag = GR_CACHE_TAG('D', 'D', 'D', 'D');
    w[3].count = ND;
    w[3].data = dd;
    memcpy(rs, w, sizeof rs);
    rs[0].data = ra;
    rs[1].data = rb;
    rs[3].data = rd;
    ra[NA] = rb[NB] = rd[ND] = 777.0f;
    path_in_tmp(path, sizeof path, "round.cache");
    assert_int_equal(gr_cache_write(path, KEY, w, 4, &err), GR_OK);
    assert_int_equal(gr_cache_read(path, KEY, rs, 4, &why, &err), GR_OK);
    assert_int_equal(why, GR_CACHE_OK);
    assert_memory_equal(ra, a, NA * sizeof *a);
    assert_memory_equal(rb, b, NB * sizeof *b);
    assert_memory_equal(rd, dd, ND * sizeof *dd);
    assert_true(ra[NA] == 777.0f && rb[NB] == 777.0f && rd[ND] == 777.0f);
    /* The file holds exactly what gr_cache_encode makes. */
    file = gr_test_read_file(path, &fn);
    mn = gr_cache_encoded_size(w, 4);
    assert_int_equal(fn, mn);
    mem = malloc(mn);
    assert_non_null(mem);
    assert_int_equal(gr_cache_encode(KEY, w, 4, mem, mn, &err), GR_OK);
    assert_memory_equal(file, mem, mn);
    /* Rewriting replaces it; no temporary stays behind. */
    dd[7] = 42.0f;
    assert_int_equal(gr_cache_write(path, KEY, w, 4, &err), GR_OK);
    assert_int_equal(gr_cache_read(path, KEY, rs, 4, &why, &err), GR_OK);
    assert_true(rd[7] == 42.0f);
    assert_no_temporaries();
    free(file);
    free(mem);
    free(a);
    free(b);
    free(dd);
    free(ra);
    free(rb);
    free(rd);
}

static void test_zero_sections(void **state)
{
    unsigned char d[56];
    gr_cache_result why = GR_CACHE_ERROR;
    gr_error err;
    (void)state;
    assert_int_equal(gr_cache_encode(7, NULL, 0, d, sizeof d, &err), GR_OK);
    assert_int_equal(gr_cache_parse(d, sizeof d, "z", 7, NULL, 0, &why, &err), GR_OK);
    assert_int_equal(why, GR_CACHE_OK);
    assert_int_equal(gr_cache_parse(d, sizeof d, "z", 8, NULL, 0, &why, &err), GR_EFORMAT);
    assert_int_equal(why, GR_CACHE_STALE);
}

/* ---- stale ------------------------------------------------------------------------------ */

static void test_stale_key(void **state)
{
    unsigned char *d = NULL;
    size_t n = 0;
    (void)state;
    d = small_encoded(&n);
    expect_parse(d, n, KEY ^ 1, GR_EFORMAT, GR_CACHE_STALE,
                 "cache.bin: written for other inputs (key 0123456789abcdef, expected "
                 "0123456789abcdee)");
    free(d);
}

static void test_stale_sections(void **state)
{
    unsigned char *d = NULL;
    size_t n = 0;
    readback r;
    gr_cache_result why = GR_CACHE_OK;
    gr_error err;
    (void)state;
    d = small_encoded(&n);
    /* A different count, a different tag, fewer and more sections. */
    readback_init(&r);
    r.s[1].count = 4;
    assert_int_equal(gr_cache_parse(d, n, "cache.bin", KEY, r.s, 2, &why, &err), GR_EFORMAT);
    assert_int_equal(why, GR_CACHE_STALE);
    assert_string_equal(err.msg,
                        "cache.bin: section 1 is 'VOLU' with 5 floats, expected 'VOLU' with 4");
    assert_guards(&r);
    readback_init(&r);
    r.s[0].tag = GR_CACHE_TAG('f', 'l', 'o', 'r');
    assert_int_equal(gr_cache_parse(d, n, "cache.bin", KEY, r.s, 2, &why, &err), GR_EFORMAT);
    assert_int_equal(why, GR_CACHE_STALE);
    assert_string_equal(err.msg,
                        "cache.bin: section 0 is 'FLOR' with 3 floats, expected 'flor' with 3");
    readback_init(&r);
    r.s[0].tag = 0x01020304u;
    assert_int_equal(gr_cache_parse(d, n, "cache.bin", KEY, r.s, 2, &why, &err), GR_EFORMAT);
    assert_string_equal(err.msg,
                        "cache.bin: section 0 is 'FLOR' with 3 floats, expected 0x01020304 with 3");
    readback_init(&r);
    assert_int_equal(gr_cache_parse(d, n, "cache.bin", KEY, r.s, 1, &why, &err), GR_EFORMAT);
    assert_int_equal(why, GR_CACHE_STALE);
    assert_string_equal(err.msg, "cache.bin: 2 sections, expected 1");
    /* Same sections in the other order: stale too (order is part of the layout). */
    {
        gr_cache_section sw[2];
        readback_init(&r);
        sw[0] = r.s[1];
        sw[1] = r.s[0];
        assert_int_equal(gr_cache_parse(d, n, "cache.bin", KEY, sw, 2, &why, &err), GR_EFORMAT);
        assert_int_equal(why, GR_CACHE_STALE);
        assert_guards(&r);
    }
    free(d);
}

/* ---- corruption -------------------------------------------------------------------------- */

static void test_truncation(void **state)
{
    unsigned char *d = NULL;
    size_t n = 0, k = 0;
    char path[512];
    (void)state;
    d = small_encoded(&n);
    expect_parse(d, 0, KEY, GR_EFORMAT, GR_CACHE_CORRUPT, "cache.bin: empty file");
    expect_parse(d, 5, KEY, GR_EFORMAT, GR_CACHE_CORRUPT, "cache.bin: truncated at byte 5");
    expect_parse(d, 50, KEY, GR_EFORMAT, GR_CACHE_CORRUPT, "cache.bin: truncated at byte 50");
    expect_parse(d, 100, KEY, GR_EFORMAT, GR_CACHE_CORRUPT,
                 "cache.bin: truncated at byte 100 of 120");
    /* Every length, even with the wrong key: corrupt, never stale or OK. */
    for (k = 0; k < n; k++) {
        expect_parse(d, k, KEY, GR_EFORMAT, GR_CACHE_CORRUPT, NULL);
        expect_parse(d, k, KEY ^ 0xff00, GR_EFORMAT, GR_CACHE_CORRUPT, NULL);
    }
    /* The same through files. */
    path_in_tmp(path, sizeof path, "trunc.cache");
    for (k = 0; k < n; k++) {
        readback r;
        gr_cache_result why = GR_CACHE_OK;
        gr_error err;
        readback_init(&r);
        gr_test_write_file(path, d, k);
        assert_int_equal(gr_cache_read(path, KEY, r.s, 2, &why, &err), GR_EFORMAT);
        assert_int_equal(why, GR_CACHE_CORRUPT);
        assert_true(strncmp(err.msg, path, strlen(path)) == 0);
        assert_guards(&r);
    }
    free(d);
}

static void test_trailing_bytes(void **state)
{
    unsigned char *d = NULL, *big = NULL;
    size_t n = 0;
    (void)state;
    d = small_encoded(&n);
    big = calloc(n + 3, 1);
    assert_non_null(big);
    memcpy(big, d, n);
    expect_parse(big, n + 3, KEY, GR_EFORMAT, GR_CACHE_CORRUPT,
                 "cache.bin: 3 bytes after the end at byte 120");
    /* Two caches end to end. */
    free(big);
    big = malloc(2 * n);
    assert_non_null(big);
    memcpy(big, d, n);
    memcpy(big + n, d, n);
    expect_parse(big, 2 * n, KEY, GR_EFORMAT, GR_CACHE_CORRUPT, NULL);
    free(big);
    free(d);
}

static void test_byte_flips(void **state)
{
    unsigned char *d = NULL;
    size_t n = 0, i = 0;
    int b = 0;
    (void)state;
    d = small_encoded(&n);
    for (i = 0; i < n; i++) {
        /* Every single-bit flip, and the byte inverted. */
        for (b = 0; b <= 8; b++) {
            unsigned char mask = (unsigned char)((b < 8) ? (1u << b) : 0xffu);
            readback r;
            gr_cache_result why = GR_CACHE_OK;
            gr_error err;
            d[i] ^= mask;
            assert_int_equal(parse_small(d, n, KEY, &r, &why, &err), GR_EFORMAT);
            if (i < 8) {
                assert_int_equal(why, GR_CACHE_FOREIGN);
            } else if (i < 12) {
                assert_int_equal(why, GR_CACHE_VERSION);
            } else {
                /* The header checksum: never mistaken for stale. */
                assert_int_equal(why, GR_CACHE_CORRUPT);
            }
            d[i] ^= mask;
        }
    }
    expect_parse(d, n, KEY, GR_OK, GR_CACHE_OK, NULL);
    d[20] ^= 1; /* in the key */
    expect_parse(d, n, KEY, GR_EFORMAT, GR_CACHE_CORRUPT, "cache.bin: header checksum mismatch");
    d[20] ^= 1;
    d[100] ^= 0x10; /* in the floats */
    expect_parse(d, n, KEY, GR_EFORMAT, GR_CACHE_CORRUPT, "cache.bin: checksum mismatch");
    free(d);
}

static void test_version(void **state)
{
    unsigned char *d = NULL;
    size_t n = 0;
    (void)state;
    d = small_encoded(&n);
    le32(d + 8, 3);
    refresh_crcs(d, n);
    expect_parse(d, n, KEY, GR_EFORMAT, GR_CACHE_VERSION, "cache.bin: version 3, this grotto reads 1");
    /* A version-3 file may have any layout after the version: judged on 12 bytes. */
    expect_parse(d, 12, KEY, GR_EFORMAT, GR_CACHE_VERSION, NULL);
    le32(d + 8, 0);
    expect_parse(d, n, KEY, GR_EFORMAT, GR_CACHE_VERSION, "cache.bin: version 0, this grotto reads 1");
    free(d);
}

static void test_foreign(void **state)
{
    static const unsigned char png[] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 13};
    static const char text[] = "[sun]\nelevation = 30\n";
    unsigned char garbage[4096];
    unsigned char *d = NULL;
    size_t n = 0, i = 0, len = 0;
    (void)state;
    expect_parse(png, sizeof png, KEY, GR_EFORMAT, GR_CACHE_FOREIGN, "cache.bin: not a grotto cache");
    expect_parse((const unsigned char *)text, strlen(text), KEY, GR_EFORMAT, GR_CACHE_FOREIGN, NULL);
    expect_parse((const unsigned char *)"x", 1, KEY, GR_EFORMAT, GR_CACHE_FOREIGN, NULL);
    gr_test_seed(7);
    for (len = 1; len <= sizeof garbage; len *= 2) {
        for (i = 0; i < len; i++) {
            garbage[i] = (unsigned char)(gr_test_rnd() * 256.0f);
        }
        expect_parse(garbage, len, KEY, GR_EFORMAT, GR_CACHE_FOREIGN, NULL);
    }
    /* The magic after a newline conversion (\r\n to \n). */
    d = small_encoded(&n);
    memmove(d + 4, d + 5, n - 5);
    expect_parse(d, n - 1, KEY, GR_EFORMAT, GR_CACHE_FOREIGN, NULL);
    free(d);
}

static void test_non_finite(void **state)
{
    unsigned char *d = NULL;
    size_t n = 0;
    float bad[3];
    gr_cache_section s[2];
    unsigned char out[256];
    gr_error err;
    (void)state;
    /* The writer refuses NaN and infinities. */
    small_sections(s);
    memcpy(bad, flor, sizeof bad);
    s[0].data = bad;
    bad[2] = NAN;
    assert_int_equal(gr_cache_encode(KEY, s, 2, out, sizeof out, &err), GR_EINVAL);
    assert_string_equal(err.msg, "cache: float 2 of section 0 ('FLOR') is not finite");
    bad[2] = -INFINITY;
    assert_int_equal(gr_cache_encode(KEY, s, 2, out, sizeof out, &err), GR_EINVAL);
    /* A file with a NaN and correct checksums (made outside the writer). */
    d = small_encoded(&n);
    le32(d + 80 + 4 * 3 + 4 * 2, 0x7fc00000u); /* VOLU[2] = NaN */
    refresh_crcs(d, n);
    expect_parse(d, n, KEY, GR_EFORMAT, GR_CACHE_CORRUPT,
                 "cache.bin: non-finite float 2 in section 1 ('VOLU')");
    le32(d + 80 + 4 * 3 + 4 * 2, 0xff800000u); /* -inf */
    refresh_crcs(d, n);
    expect_parse(d, n, KEY, GR_EFORMAT, GR_CACHE_CORRUPT, NULL);
    le32(d + 80 + 4 * 3 + 4 * 2, 0x7f7fffffu); /* FLT_MAX: fine */
    refresh_crcs(d, n);
    expect_parse(d, n, KEY, GR_OK, GR_CACHE_OK, NULL);
    free(d);
}

static void test_crafted_headers(void **state)
{
    unsigned char *d = NULL, *c = NULL;
    size_t n = 0;
    (void)state;
    d = small_encoded(&n);
    c = malloc(n);
    assert_non_null(c);
    /* Byte order mark as a big-endian memory dump would have it. */
    memcpy(c, d, n);
    memcpy(c + 12, "\x01\x02\x03\x04", 4);
    refresh_crcs(c, n);
    expect_parse(c, n, KEY, GR_EFORMAT, GR_CACHE_CORRUPT,
                 "cache.bin: byte order mark 0x04030201, expected 0x01020304");
    /* Too many sections, before the table is read. */
    memcpy(c, d, n);
    le32(c + 32, 65);
    expect_parse(c, n, KEY, GR_EFORMAT, GR_CACHE_CORRUPT, "cache.bin: 65 sections, the limit is 64");
    le32(c + 32, 0xffffffffu);
    expect_parse(c, n, KEY, GR_EFORMAT, GR_CACHE_CORRUPT, NULL);
    /* Huge counts with a valid header checksum: rejected, nothing read. */
    memcpy(c, d, n);
    le64(c + 48, 0x8000000000000000ULL);
    refresh_crcs(c, n);
    expect_parse(c, n, KEY, GR_EFORMAT, GR_CACHE_CORRUPT,
                 "cache.bin: sections hold more than 2147483648 floats");
    memcpy(c, d, n);
    le64(c + 48, GR_CACHE_MAX_FLOATS);
    le64(c + 64, 1);
    refresh_crcs(c, n);
    expect_parse(c, n, KEY, GR_EFORMAT, GR_CACHE_CORRUPT, NULL);
    /* Counts that move floats between sections, size field kept. */
    memcpy(c, d, n);
    le64(c + 48, 4);
    le64(c + 64, 4);
    refresh_crcs(c, n);
    expect_parse(c, n, KEY, GR_EFORMAT, GR_CACHE_STALE, NULL);
    /* A size field that disagrees with the table. */
    memcpy(c, d, n);
    le64(c + 24, n + 4);
    refresh_crcs(c, n);
    expect_parse(c, n, KEY, GR_EFORMAT, GR_CACHE_CORRUPT,
                 "cache.bin: header says 124 bytes, its sections make 120");
    /* Counts and size grown together past the data that is there. */
    memcpy(c, d, n);
    le64(c + 64, 1000);
    le64(c + 24, 120 + 4 * 995);
    refresh_crcs(c, n);
    expect_parse(c, n, KEY, GR_EFORMAT, GR_CACHE_CORRUPT, "cache.bin: truncated at byte 120 of 4100");
    /* Reserved fields. */
    memcpy(c, d, n);
    c[36] = 1;
    refresh_crcs(c, n);
    expect_parse(c, n, KEY, GR_EFORMAT, GR_CACHE_CORRUPT,
                 "cache.bin: reserved field at byte 36 is not zero");
    memcpy(c, d, n);
    c[60] = 1;
    refresh_crcs(c, n);
    expect_parse(c, n, KEY, GR_EFORMAT, GR_CACHE_CORRUPT,
                 "cache.bin: reserved field at byte 60 is not zero");
    free(c);
    free(d);
}

/* ---- files ------------------------------------------------------------------------------ */

static void test_missing_and_unreadable(void **state)
{
    char path[512];
    readback r;
    gr_cache_result why = GR_CACHE_OK;
    gr_error err;
    (void)state;
    path_in_tmp(path, sizeof path, "no-such.cache");
    readback_init(&r);
    assert_int_equal(gr_cache_read(path, KEY, r.s, 2, &why, &err), GR_EIO);
    assert_int_equal(why, GR_CACHE_MISSING);
    assert_true(strstr(err.msg, "no-such.cache: no such file") != NULL);
    /* A directory is not a cache. */
    assert_int_equal(gr_cache_read(gr_test_tmpdir(), KEY, r.s, 2, &why, &err), GR_EIO);
    assert_int_equal(why, GR_CACHE_ERROR);
    assert_true(strstr(err.msg, ": not a regular file") != NULL);
    /* Unreadable (root reads anything: checked only when not root). */
    if (geteuid() != 0) {
        unsigned char *d = NULL;
        size_t n = 0;
        d = small_encoded(&n);
        path_in_tmp(path, sizeof path, "locked.cache");
        gr_test_write_file(path, d, n);
        assert_int_equal(chmod(path, 0), 0);
        assert_int_equal(gr_cache_read(path, KEY, r.s, 2, &why, &err), GR_EIO);
        assert_int_equal(why, GR_CACHE_ERROR);
        assert_true(strstr(err.msg, ": cannot open: ") != NULL);
        assert_int_equal(chmod(path, 0600), 0);
        assert_int_equal(remove(path), 0);
        free(d);
    }
    /* NULL why and err are accepted. */
    path_in_tmp(path, sizeof path, "no-such.cache");
    assert_int_equal(gr_cache_read(path, KEY, r.s, 2, NULL, NULL), GR_EIO);
}

static void test_atomic_write(void **state)
{
    char path[512], names[4096], bad_path[512];
    gr_cache_section s[2];
    float bad[3];
    unsigned char *before = NULL, *after = NULL;
    size_t nb = 0, na = 0;
    gr_error err;
    (void)state;
    small_sections(s);
    path_in_tmp(path, sizeof path, "keep.cache");
    assert_int_equal(gr_cache_write(path, KEY, s, 2, &err), GR_OK);
    list_dir(names, sizeof names);
    assert_true(strstr(names, "keep.cache\n") != NULL);
    assert_no_temporaries();
    before = gr_test_read_file(path, &nb);
    /* A refused write (NaN) leaves the old file as it was. */
    memcpy(bad, flor, sizeof bad);
    bad[0] = NAN;
    s[0].data = bad;
    assert_int_equal(gr_cache_write(path, KEY ^ 5, s, 2, &err), GR_EINVAL);
    assert_true(strncmp(err.msg, path, strlen(path)) == 0);
    after = gr_test_read_file(path, &na);
    assert_int_equal(na, nb);
    assert_memory_equal(after, before, nb);
    assert_no_temporaries();
    /* A write that cannot happen (no such directory): an error, no file. */
    s[0].data = flor;
    path_in_tmp(bad_path, sizeof bad_path, "no/dir/x.cache");
    assert_int_equal(gr_cache_write(bad_path, KEY, s, 2, &err), GR_EIO);
    assert_no_temporaries();
    /* Replacing a file that is there. */
    assert_int_equal(gr_cache_write(path, KEY ^ 5, s, 2, &err), GR_OK);
    {
        readback r;
        gr_cache_result why = GR_CACHE_OK;
        readback_init(&r);
        assert_int_equal(gr_cache_read(path, KEY, r.s, 2, &why, &err), GR_EFORMAT);
        assert_int_equal(why, GR_CACHE_STALE);
        assert_int_equal(gr_cache_read(path, KEY ^ 5, r.s, 2, &why, &err), GR_OK);
    }
    list_dir(names, sizeof names);
    assert_no_temporaries();
    free(before);
    free(after);
}

/* ---- arguments ------------------------------------------------------------------------ */

static void test_bad_arguments(void **state)
{
    gr_cache_section s[2];
    unsigned char out[256];
    unsigned char *d = NULL;
    size_t n = 0;
    gr_cache_result why = GR_CACHE_OK;
    gr_error err;
    (void)state;
    small_sections(s);
    assert_int_equal(gr_cache_encode(KEY, s, 2, out, 119, &err), GR_ERANGE);
    assert_string_equal(err.msg, "cache: buffer of 119 bytes, the cache needs 120");
    assert_int_equal(gr_cache_encode(KEY, s, 2, NULL, 0, &err), GR_ERANGE);
    assert_int_equal(gr_cache_encode(KEY, s, -1, out, sizeof out, &err), GR_ERANGE);
    assert_string_equal(err.msg, "cache: -1 sections (limit 64)");
    assert_int_equal(gr_cache_encode(KEY, NULL, 1, out, sizeof out, &err), GR_EINVAL);
    s[1].data = NULL;
    assert_int_equal(gr_cache_encode(KEY, s, 2, out, sizeof out, &err), GR_EINVAL);
    assert_string_equal(err.msg, "cache: section 1 ('VOLU') has no buffer");
    assert_int_equal(gr_cache_write(NULL, KEY, s, 2, &err), GR_EINVAL);
    s[1].data = volu;
    s[1].count = GR_CACHE_MAX_FLOATS;
    assert_int_equal(gr_cache_write("/nonexistent/x.cache", KEY, s, 2, &err), GR_ERANGE);
    assert_string_equal(err.msg, "/nonexistent/x.cache: sections hold more than 2147483648 floats");
    /* Reading with bad sections: ERROR, before the data is looked at. */
    d = small_encoded(&n);
    small_sections(s);
    s[0].data = NULL;
    assert_int_equal(gr_cache_parse(d, n, "c", KEY, s, 2, &why, &err), GR_EINVAL);
    assert_int_equal(why, GR_CACHE_ERROR);
    assert_int_equal(gr_cache_parse(d, n, "c", KEY, s, 65, &why, &err), GR_ERANGE);
    assert_int_equal(why, GR_CACHE_ERROR);
    assert_int_equal(gr_cache_parse(NULL, 5, "c", KEY, s, 0, &why, &err), GR_EINVAL);
    assert_int_equal(why, GR_CACHE_ERROR);
    assert_int_equal(gr_cache_read(NULL, KEY, s, 0, &why, &err), GR_EINVAL);
    assert_int_equal(why, GR_CACHE_ERROR);
    /* NULL name: "cache". */
    assert_int_equal(gr_cache_parse(d, 3, NULL, KEY, s, 0, &why, &err), GR_EFORMAT);
    assert_string_equal(err.msg, "cache: truncated at byte 3");
    free(d);
}

/* ---- key hashing ------------------------------------------------------------------------ */

static void test_hash(void **state)
{
    static const unsigned char one_le[8] = {1, 0, 0, 0, 0, 0, 0, 0};
    static const unsigned char f1[4] = {0x00, 0x00, 0x80, 0x3f};
    static const unsigned char d1[8] = {0, 0, 0, 0, 0, 0, 0xf0, 0x3f};
    uint64_t h = GR_HASH_INIT;
    (void)state;
    /* The published FNV-1a 64 test vectors. */
    assert_true(gr_hash_bytes(h, "", 0) == 0xcbf29ce484222325ULL);
    assert_true(gr_hash_bytes(h, "a", 1) == 0xaf63dc4c8601ec8cULL);
    assert_true(gr_hash_bytes(h, "foobar", 6) == 0x85944171f73967e8ULL);
    assert_true(gr_hash_bytes(gr_hash_bytes(h, "foo", 3), "bar", 3) == 0x85944171f73967e8ULL);
    /* Values go in low byte first, whatever the host. */
    assert_true(gr_hash_u64(h, 1) == gr_hash_bytes(h, one_le, 8));
    assert_true(gr_hash_f32(h, 1.0f) == gr_hash_bytes(h, f1, 4));
    assert_true(gr_hash_f64(h, 1.0) == gr_hash_bytes(h, d1, 8));
    /* Exact bits: -0 and +0 are different inputs. */
    assert_true(gr_hash_f32(h, 0.0f) != gr_hash_f32(h, -0.0f));
    assert_true(gr_hash_u64(gr_hash_u64(h, 1), 2) != gr_hash_u64(gr_hash_u64(h, 2), 1));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc64),
        cmocka_unit_test(test_exact_bytes),
        cmocka_unit_test(test_encoded_size),
        cmocka_unit_test(test_round_trip_memory),
        cmocka_unit_test(test_round_trip_file),
        cmocka_unit_test(test_zero_sections),
        cmocka_unit_test(test_stale_key),
        cmocka_unit_test(test_stale_sections),
        cmocka_unit_test(test_truncation),
        cmocka_unit_test(test_trailing_bytes),
        cmocka_unit_test(test_byte_flips),
        cmocka_unit_test(test_version),
        cmocka_unit_test(test_foreign),
        cmocka_unit_test(test_non_finite),
        cmocka_unit_test(test_crafted_headers),
        cmocka_unit_test(test_missing_and_unreadable),
        cmocka_unit_test(test_atomic_write),
        cmocka_unit_test(test_bad_arguments),
        cmocka_unit_test(test_hash),
    };
    return cmocka_run_group_tests(tests, gr_test_tmpdir_setup, gr_test_tmpdir_teardown);
}
