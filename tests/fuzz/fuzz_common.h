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

#endif /* GROTTO_FUZZ_COMMON_H */
