/*
 * file.c - whole-file reads, atomic writes, the C library allocator.
 *
 * Atomic write: the bytes go to "<path>.tmp-<pid>-<n>" in the same
 * directory (so rename() stays on one file system), which is flushed,
 * fsync'ed and renamed over the target. rename() within a directory is
 * atomic on POSIX: a reader sees the old file or the new one, never a
 * truncated one. On any failure the temporary file is removed.
 *
 * A process killed while writing (SIGKILL, or SIGINT/SIGTERM, which grotto
 * does not catch) leaves its temporary file behind. So that these do not
 * pile up, every write first removes the "<path>.tmp-<pid>-<n>" files next
 * to path whose pid is not a running process (kill(pid, 0) fails with
 * ESRCH): exactly that name pattern, never anything else, and never the
 * file of a live process (a reused pid only delays the removal).
 */
#define _POSIX_C_SOURCE 200809L
#include "grotto/io.h"
#include "io_int.h"

/* The clean-up of dead writers' temporary files needs a directory
 * listing: POSIX systems have one; a bare-metal C library (newlib for
 * arm-none-eabi has no <dirent.h>) does not, and there the clean-up is
 * left out (writes are still atomic: temporary name, then rename). */
#if defined(__unix__) || defined(__APPLE__) || defined(__CYGWIN__)
#define GR_IO_LIST_DIR 1
#include <dirent.h>
#else
#define GR_IO_LIST_DIR 0
#endif
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static void *std_realloc(void *ud, void *p, size_t old_size, size_t new_size)
{
    (void)ud;
    (void)old_size;
    if (new_size == 0) {
        free(p);
        return NULL;
    }
    return realloc(p, new_size);
}

static const gr_allocator stdlib_allocator = {std_realloc, NULL};

const gr_allocator *gr_stdlib_allocator(void)
{
    return &stdlib_allocator;
}

void *gr__alloc(const gr_allocator *a, size_t n)
{
    if (a == NULL) {
        a = &stdlib_allocator;
    }
    return (n == 0) ? NULL : a->realloc(a->ud, NULL, 0, n);
}

void *gr__realloc(const gr_allocator *a, void *p, size_t old_n, size_t new_n)
{
    if (a == NULL) {
        a = &stdlib_allocator;
    }
    return a->realloc(a->ud, p, old_n, new_n);
}

void gr__free(const gr_allocator *a, void *p, size_t n)
{
    if (p == NULL) {
        return;
    }
    if (a == NULL) {
        a = &stdlib_allocator;
    }
    (void)a->realloc(a->ud, p, n, 0);
}

#define READ_LIMIT ((size_t)1 << 30)

gr_status gr_read_file(const char *path, const gr_allocator *a, char **out, size_t *size,
                       gr_error *err)
{
    FILE *f = NULL;
    char *buf = NULL;
    size_t len = 0, cap = 0;

    *out = NULL;
    *size = 0;
    f = fopen(path, "rb");
    if (f == NULL) {
        return gr_error_set(err, GR_EIO, "%s: cannot open: %s", path, strerror(errno));
    }
    for (;;) {
        size_t got = 0;
        if (cap - len < 4096 + 1) {
            size_t ncap = (cap == 0) ? 65536 : cap * 2;
            char *nb = NULL;
            if (ncap > READ_LIMIT + 4096 + 1) {
                ncap = READ_LIMIT + 4096 + 1;
            }
            if (ncap <= cap) {
                gr__free(a, buf, cap);
                fclose(f);
                return gr_error_set(err, GR_ERANGE, "%s: file larger than the 1 GiB limit", path);
            }
            nb = (char *)gr__realloc(a, buf, cap, ncap);
            if (nb == NULL) {
                gr__free(a, buf, cap);
                fclose(f);
                return gr_error_set(err, GR_ENOMEM, "%s: out of memory reading the file", path);
            }
            buf = nb;
            cap = ncap;
        }
        got = fread(buf + len, 1, cap - len - 1, f);
        len += got;
        if (got == 0) {
            break;
        }
    }
    if (ferror(f)) {
        int e = errno;
        gr__free(a, buf, cap);
        fclose(f);
        return gr_error_set(err, GR_EIO, "%s: read error: %s", path, strerror(e));
    }
    fclose(f);
    if (len > READ_LIMIT) {
        gr__free(a, buf, cap);
        return gr_error_set(err, GR_ERANGE, "%s: file larger than the 1 GiB limit", path);
    }
    /* Shrink to len + 1 so the documented free size is exact. */
    {
        char *nb = (char *)gr__realloc(a, buf, cap, len + 1);
        if (nb == NULL) {
            gr__free(a, buf, cap);
            return gr_error_set(err, GR_ENOMEM, "%s: out of memory reading the file", path);
        }
        buf = nb;
    }
    buf[len] = '\0';
    *out = buf;
    *size = len;
    return GR_OK;
}

/* Removes the temporary files of dead writers of path (see the top of the
 * file). Best effort: any error just leaves the files. */
#if GR_IO_LIST_DIR
static void remove_stale_temps(const char *path)
{
    char dir[GR_PATH_MAX], full[GR_PATH_MAX + 256];
    const char *slash = strrchr(path, '/');
    const char *base = (slash != NULL) ? slash + 1 : path;
    size_t bl = strlen(base);
    DIR *d = NULL;
    struct dirent *e = NULL;

    if (bl == 0) {
        return;
    }
    if (slash == NULL) {
        memcpy(dir, ".", 2);
    } else if (slash == path) {
        memcpy(dir, "/", 2);
    } else {
        size_t n = (size_t)(slash - path);
        if (n >= sizeof dir) {
            return;
        }
        memcpy(dir, path, n);
        dir[n] = '\0';
    }
    d = opendir(dir);
    if (d == NULL) {
        return;
    }
    while ((e = readdir(d)) != NULL) {
        const char *p = e->d_name;
        long pid = 0;
        int digits = 0;
        if (strncmp(p, base, bl) != 0 || strncmp(p + bl, ".tmp-", 5) != 0) {
            continue;
        }
        for (p += bl + 5; *p >= '0' && *p <= '9' && digits < 9; p++, digits++) {
            pid = pid * 10 + (*p - '0');
        }
        if (digits == 0 || *p != '-' || p[1] == '\0') {
            continue;
        }
        for (p++; *p >= '0' && *p <= '9'; p++) {
        }
        if (*p != '\0' || pid <= 0 || pid == (long)getpid()) {
            continue;
        }
        if (kill((pid_t)pid, 0) == 0 || errno != ESRCH) {
            continue;
        }
        if (snprintf(full, sizeof full, "%s/%s", dir, e->d_name) < (int)sizeof full) {
            (void)unlink(full);
        }
    }
    closedir(d);
}
#else
static void remove_stale_temps(const char *path) { (void)path; }
#endif

gr_status gr_write_file_atomic(const char *path, const void *data, size_t size, gr_error *err)
{
    static unsigned counter = 0;
    char tmp[GR_PATH_MAX + 64];
    FILE *f = NULL;
    int n = 0;

    n = snprintf(tmp, sizeof tmp, "%s.tmp-%ld-%u", path, (long)getpid(), counter++);
    if (n < 0 || (size_t)n >= sizeof tmp) {
        return gr_error_set(err, GR_ERANGE, "%s: path too long", path);
    }
    remove_stale_temps(path);
    f = fopen(tmp, "wb");
    if (f == NULL) {
        return gr_error_set(err, GR_EIO, "%s: cannot write: %s", path, strerror(errno));
    }
    if ((size != 0 && fwrite(data, 1, size, f) != size) || fflush(f) != 0 ||
        fsync(fileno(f)) != 0) {
        int e = errno;
        fclose(f);
        remove(tmp);
        return gr_error_set(err, GR_EIO, "%s: write failed: %s", path, strerror(e));
    }
    if (fclose(f) != 0) {
        int e = errno;
        remove(tmp);
        return gr_error_set(err, GR_EIO, "%s: write failed: %s", path, strerror(e));
    }
    if (rename(tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        return gr_error_set(err, GR_EIO, "%s: cannot rename into place: %s", path, strerror(e));
    }
    return GR_OK;
}
