/*
 * fuzz_common.h - shared by the fuzz targets in tests/fuzz/ (docs/robustness.md).
 *
 * A checking allocator for the readers that take a gr_allocator: each block
 * carries its size in a header, and a resize or free that names another size
 * than the block has (the allocator contract of grotto/core.h) aborts, so
 * libFuzzer reports it as a crash. The count of live blocks must come back to
 * zero after every input (fuzz_alloc_check_empty). ASan sees the user part as
 * an exactly sized block (the header is separate), so any overrun is caught.
 *
 * fuzz_require(cond): aborts when an invariant of the reader's contract does
 * not hold (a crash for libFuzzer, with the condition on stderr).
 */
#ifndef GROTTO_FUZZ_COMMON_H
#define GROTTO_FUZZ_COMMON_H

#include "grotto/io.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define fuzz_require(cond)                                                                     \
    do {                                                                                       \
        if (!(cond)) {                                                                         \
            fprintf(stderr, "%s:%d: fuzz invariant failed: %s\n", __FILE__, __LINE__, #cond);  \
            abort();                                                                           \
        }                                                                                      \
    } while (0)

typedef struct fuzz_alloc_state {
    long live;   /* blocks allocated and not yet freed */
} fuzz_alloc_state;

/* Blocks are [size_t size][pad to 16][user bytes]; the user part is what the
 * reader sees. */
#define FUZZ_HDR 16u

static inline void *fuzz_realloc(void *ud, void *p, size_t old_size, size_t new_size)
{
    fuzz_alloc_state *st = (fuzz_alloc_state *)ud;
    unsigned char *b = NULL, *nb = NULL;
    size_t have = 0;
    if (p != NULL) {
        b = (unsigned char *)p - FUZZ_HDR;
        memcpy(&have, b, sizeof have);
        if (have != old_size) {
            fprintf(stderr, "fuzz allocator: block of %zu bytes resized/freed as %zu bytes\n", have,
                    old_size);
            abort();
        }
    } else if (old_size != 0) {
        fprintf(stderr, "fuzz allocator: NULL block with old size %zu\n", old_size);
        abort();
    }
    if (new_size == 0) {
        if (b != NULL) {
            free(b);
            st->live--;
        }
        return NULL;
    }
    nb = (unsigned char *)malloc(FUZZ_HDR + new_size);
    if (nb == NULL) {
        return NULL; /* p untouched, as the contract says */
    }
    memcpy(nb, &new_size, sizeof new_size);
    if (b != NULL) {
        memcpy(nb + FUZZ_HDR, p, (old_size < new_size) ? old_size : new_size);
        free(b);
    } else {
        st->live++;
    }
    return nb + FUZZ_HDR;
}

static inline void fuzz_alloc_init(gr_allocator *a, fuzz_alloc_state *st)
{
    st->live = 0;
    a->realloc = fuzz_realloc;
    a->ud = st;
}

/* An error report must be set, match the status, and be one NUL-terminated
 * line. */
static inline void fuzz_check_error(gr_status st, const gr_error *err)
{
    const char *end = (const char *)memchr(err->msg, '\0', sizeof err->msg);
    fuzz_require(st != GR_OK);
    fuzz_require(err->code == st);
    fuzz_require(end != NULL && end > err->msg);
    fuzz_require(memchr(err->msg, '\n', (size_t)(end - err->msg)) == NULL);
}

/* A NUL-terminated copy in an exactly sized block (so ASan sees any read past
 * the end), for the readers that want a C string. */
static inline char *fuzz_strndup(const uint8_t *data, size_t size)
{
    char *s = (char *)malloc(size + 1);
    fuzz_require(s != NULL);
    if (size > 0) {
        memcpy(s, data, size);
    }
    s[size] = '\0';
    return s;
}

/* The scene printed (gr_scene_format) into a malloc'ed string. */
static inline char *fuzz_format_scene(const gr_scene *s, size_t *len)
{
    size_t n = gr_scene_format(s, NULL, 0);
    char *buf = (char *)malloc(n + 1);
    fuzz_require(buf != NULL);
    fuzz_require(gr_scene_format(s, buf, n + 1) == n);
    fuzz_require(strlen(buf) == n);
    *len = n;
    return buf;
}

/* The scene's promise: printed, it parses again (what says whose print it
 * is, for the message) and prints to the same text. Aborts otherwise. */
static inline void fuzz_scene_round_trip(const gr_scene *s, const char *what)
{
    gr_scene again;
    gr_error err;
    size_t na = 0, nb = 0;
    char *a = fuzz_format_scene(s, &na), *b = NULL;
    gr_scene_default(&again);
    if (gr_scene_parse(a, na, "fuzz.ini", &again, &err) != GR_OK) {
        fprintf(stderr, "%s does not print to a parsable file: %s\n", what, err.msg);
        abort();
    }
    b = fuzz_format_scene(&again, &nb);
    if (na != nb || memcmp(a, b, na) != 0) {
        fprintf(stderr, "round trip differs:\n--- first\n%s\n--- second\n%s\n", a, b);
        abort();
    }
    free(a);
    free(b);
}

/* An environment-map reader (gr_pfm_parse, gr_hdr_parse) on the input,
 * through the checking allocator. On failure: one line, an empty map, no
 * memory kept. On success: a size within 32768 x 32768, every texel finite
 * and >= 0, and, when min_bytes is not 0, at least min_bytes of input per
 * texel (a format without compression must really hold its pixels); the
 * map then freed with its allocated size. */
typedef gr_status (*fuzz_map_parser)(const unsigned char *data, size_t len, const char *name,
                                     const gr_allocator *a, gr_envmap *out, gr_error *err);

static inline int fuzz_envmap(fuzz_map_parser parse, const uint8_t *data, size_t size,
                              const char *name, size_t min_bytes)
{
    gr_allocator a;
    fuzz_alloc_state as;
    gr_envmap m;
    gr_error err;
    gr_status st = GR_OK;
    size_t i = 0, n = 0;

    fuzz_alloc_init(&a, &as);
    memset(&err, 0, sizeof err);
    st = parse(data, size, name, &a, &m, &err);
    if (st != GR_OK) {
        fuzz_check_error(st, &err);
        fuzz_require(m.rgb == NULL && m.width == 0 && m.height == 0);
        fuzz_require(as.live == 0);
        return 0;
    }
    fuzz_require(m.width >= 1 && m.width <= 32768 && m.height >= 1 && m.height <= 32768);
    n = (size_t)m.width * (size_t)m.height;
    fuzz_require(min_bytes == 0 || n <= size / min_bytes);
    for (i = 0; i < 3u * n; i++) {
        fuzz_require(m.rgb[i] >= 0.0f && m.rgb[i] - m.rgb[i] == 0.0f);
    }
    gr_envmap_free(&m, &a);
    fuzz_require(as.live == 0);
    return 0;
}

#endif /* GROTTO_FUZZ_COMMON_H */
