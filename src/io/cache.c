/*
 * cache.c - the precompute cache as a file (docs/cache.md): written
 * atomically, read by streaming it through the format's checker
 * (src/cache/, gr__cache_check) with a fixed stack buffer, so reading never
 * allocates and a hostile file can neither read nor write out of bounds.
 */
#define _POSIX_C_SOURCE 200809L
#include "grotto/io.h"
#include "io_int.h"
#include "../cache/cache_int.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#define fail gr__cache_fail

gr_status gr_cache_write(const char *path, uint64_t key, const gr_cache_section *secs, int n,
                         gr_error *err)
{
    size_t len = 0;
    unsigned char *buf = NULL;
    gr_status st = GR_OK;
    if (path == NULL) {
        return gr_error_set(err, GR_EINVAL, "cache: no path given");
    }
    len = gr_cache_encoded_size(secs, n);
    if (len == 0) {
        /* Let encode name the problem. */
        return gr__cache_encode(path, key, secs, n, NULL, 0, err);
    }
    buf = (unsigned char *)gr__alloc(NULL, len);
    if (buf == NULL) {
        return gr_error_set(err, GR_ENOMEM, "%s: out of memory encoding the cache (%zu bytes)", path,
                            len);
    }
    st = gr__cache_encode(path, key, secs, n, buf, len, err);
    if (st == GR_OK) {
        st = gr_write_file_atomic(path, buf, len, err);
    }
    gr__free(NULL, buf, len);
    return st;
}

/* The file's bytes for the checker; a read error names itself in
 * s->io_error. */
static size_t file_read(gr__cache_source *s, unsigned char *buf, size_t n)
{
    FILE *f = (FILE *)s->ctx;
    size_t got = 0;
    while (got < n) {
        size_t k = fread(buf + got, 1, n - got, f);
        if (k == 0) {
            if (ferror(f)) {
                s->io_error = strerror((errno != 0) ? errno : EIO);
            }
            break;
        }
        got += k;
    }
    return got;
}

gr_status gr_cache_read(const char *path, uint64_t key, gr_cache_section *secs, int n,
                        gr_cache_result *why, gr_error *err)
{
    gr__cache_source s;
    FILE *f = NULL;
    struct stat sb;
    uint64_t total = 0;
    gr_status st = GR_OK;
    if (path == NULL) {
        return fail(err, why, GR_CACHE_ERROR, GR_EINVAL, "cache", "no path given");
    }
    st = gr__cache_check_sections(secs, n, 1, &total, path, why, err);
    if (st != GR_OK) {
        return st;
    }
    memset(&s, 0, sizeof s);
    errno = 0;
    f = fopen(path, "rb");
    if (f == NULL) {
        if (errno == ENOENT) {
            return fail(err, why, GR_CACHE_MISSING, GR_EIO, path, "no such file");
        }
        return fail(err, why, GR_CACHE_ERROR, GR_EIO, path, "cannot open: %s", strerror(errno));
    }
    if (fstat(fileno(f), &sb) != 0) {
        int e = errno;
        fclose(f);
        return fail(err, why, GR_CACHE_ERROR, GR_EIO, path, "cannot stat: %s", strerror(e));
    }
    if (!S_ISREG(sb.st_mode) || sb.st_size < 0) {
        fclose(f);
        return fail(err, why, GR_CACHE_ERROR, GR_EIO, path, "not a regular file");
    }
    s.read = file_read;
    s.ctx = f;
    s.len = (uint64_t)sb.st_size;
    st = gr__cache_check(&s, path, key, secs, n, why, err);
    fclose(f);
    return st;
}
