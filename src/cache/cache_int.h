/*
 * cache_int.h - the cache format's checker over any byte source, shared
 * with io/cache.c, which streams a file through it (not public).
 */
#ifndef GROTTO_CACHE_INT_H
#define GROTTO_CACHE_INT_H

#include "grotto/cache.h"

/* Bytes from memory (mem) or from a reader whose total length is known. */
typedef struct gr__cache_source gr__cache_source;
struct gr__cache_source {
    const unsigned char *mem; /* NULL: read through read */
    /* Up to n bytes; fewer only at the end or on an error, which sets
     * io_error. */
    size_t (*read)(gr__cache_source *s, unsigned char *buf, size_t n);
    void *ctx;
    uint64_t len;         /* bytes the source holds */
    uint64_t pos;         /* bytes read so far */
    const char *io_error; /* set by read on an error: what went wrong */
};

/* The whole check of gr_cache_parse over s (s->pos = 0). */
gr_status gr__cache_check(gr__cache_source *s, const char *name, uint64_t key,
                          gr_cache_section *secs, int n, gr_cache_result *why, gr_error *err);

/* Checks n, secs, the counts and (need_data) the buffers; *total gets the
 * number of floats. Reports as an ERROR outcome. */
gr_status gr__cache_check_sections(const gr_cache_section *secs, int n, int need_data,
                                   uint64_t *total, const char *name, gr_cache_result *why,
                                   gr_error *err);

/* gr_cache_encode with name in its messages. */
gr_status gr__cache_encode(const char *name, uint64_t key, const gr_cache_section *secs, int n,
                           unsigned char *out, size_t cap, gr_error *err);

/* Sets *why and err to "NAME: <fmt ...>" (gr_error_set's conversions) and
 * returns st. */
gr_status gr__cache_fail(gr_error *err, gr_cache_result *why, gr_cache_result r, gr_status st,
                         const char *name, const char *fmt, ...);

#endif /* GROTTO_CACHE_INT_H */
