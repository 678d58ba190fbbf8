/*
 * cache.c - the byte format of the precomputed fields (docs/cache.md):
 * sections of 32-bit floats under a 64-bit key of the inputs, little-endian
 * (encoded byte by byte, so big-endian hosts write and read the same
 * bytes), a CRC-64 of the header and one of the whole file. Freestanding:
 * memory only (io/cache.c streams a file through gr__cache_check).
 *
 * Checking never allocates: the bytes are streamed through a stack buffer
 * into the caller's sections, and every field is checked against the
 * length and the caller's sections before a byte is copied, so hostile
 * bytes can neither read nor write out of bounds nor make anything large be
 * allocated. Order of the checks (the first failure is reported): magic,
 * version, byte order mark, section count limit, header length, header
 * checksum, header fields, length, key, sections, whole-file checksum,
 * finite floats.
 */
#include "grotto/cache.h"
#include "cache_int.h"

#include <inttypes.h>
#ifndef PRIu64
/* newlib (arm-none-eabi) leaves them out; its uint64_t is unsigned long long */
#define PRIu64 "llu"
#endif
#ifndef PRIx64
#define PRIx64 "llx"
#endif
#ifndef PRIu32
#define PRIu32 "u"
#endif
#ifndef PRIx32
#define PRIx32 "x"
#endif
#include <stdarg.h>
#include <string.h>

GR_STATIC_ASSERT(sizeof(float) == 4, float_is_32_bits);
GR_STATIC_ASSERT(sizeof(double) == 8, double_is_64_bits);

/* ---- the layout --------------------------------------------------------------- */

static const unsigned char cache_magic[8] = {0x89, 'G', 'R', 'C', 0x0d, 0x0a, 0x1a, 0x0a};

#define BOM 0x01020304u
#define FIXED_LEN 40u   /* magic, version, bom, key, size, n, reserved */
#define ENTRY_LEN 16u   /* tag, reserved, count */
#define CRC_LEN 8u
#define CHUNK 8192u     /* a multiple of 4: sections start at multiples of 4 */
#define MAX_HEADER (FIXED_LEN + GR_CACHE_MAX_SECTIONS * ENTRY_LEN + CRC_LEN)

/* Header length with its checksum, and the whole file's length, for n
 * sections holding total floats (total <= 2^31: no overflow in 64 bits). */
static uint64_t header_len(uint64_t n) { return FIXED_LEN + (n * ENTRY_LEN) + CRC_LEN; }
static uint64_t file_len(uint64_t n, uint64_t total) { return header_len(n) + (4u * total) + CRC_LEN; }

static void put32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)(v & 0xffu);
    p[1] = (unsigned char)((v >> 8) & 0xffu);
    p[2] = (unsigned char)((v >> 16) & 0xffu);
    p[3] = (unsigned char)((v >> 24) & 0xffu);
}
static void put64(unsigned char *p, uint64_t v)
{
    put32(p, (uint32_t)(v & 0xffffffffu));
    put32(p + 4, (uint32_t)(v >> 32));
}
static uint32_t get32(const unsigned char *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}
static uint64_t get64(const unsigned char *p) { return (uint64_t)get32(p) | ((uint64_t)get32(p + 4) << 32); }

static uint32_t float_bits(float x)
{
    uint32_t u = 0;
    memcpy(&u, &x, sizeof u);
    return u;
}
static float bits_float(uint32_t u)
{
    float x = 0.0f;
    memcpy(&x, &u, sizeof x);
    return x;
}
static int bits_finite(uint32_t u) { return (u & 0x7f800000u) != 0x7f800000u; }

/* ---- CRC-64/XZ ------------------------------------------------------------------ */

typedef struct crc_table {
    uint64_t t[256];
} crc_table;

static void crc_init(crc_table *tab)
{
    unsigned i = 0, k = 0;
    for (i = 0; i < 256; i++) {
        uint64_t c = i;
        for (k = 0; k < 8; k++) {
            c = (c & 1u) ? ((c >> 1) ^ 0xc96c5795d7870f42ULL) : (c >> 1);
        }
        tab->t[i] = c;
    }
}

static uint64_t crc_update(const crc_table *tab, uint64_t crc, const unsigned char *p, size_t n)
{
    size_t i = 0;
    crc = ~crc;
    for (i = 0; i < n; i++) {
        crc = tab->t[(crc ^ p[i]) & 0xffu] ^ (crc >> 8);
    }
    return ~crc;
}

uint64_t gr_cache_crc64(uint64_t crc, const void *p, size_t n)
{
    crc_table tab;
    crc_init(&tab);
    return crc_update(&tab, crc, (const unsigned char *)p, n);
}

/* ---- messages --------------------------------------------------------------------- */

/* Sets *why and err to "NAME: <fmt ...>" and returns st (gr_error_set's
 * conversions). */
gr_status gr__cache_fail(gr_error *err, gr_cache_result *why, gr_cache_result r, gr_status st,
                         const char *name, const char *fmt, ...)
{
    gr_error tmp;
    va_list ap;
    if (why != NULL) {
        *why = r;
    }
    if (err == NULL) {
        return st;
    }
    va_start(ap, fmt);
    (void)gr_error_vset(&tmp, st, fmt, ap);
    va_end(ap);
    return gr_error_set(err, st, "%s: %s", name, tmp.msg);
}
#define fail gr__cache_fail

/* A tag for messages: 'FLOR' when printable, else 0x464c4f52. */
static const char *tag_str(uint32_t tag, char buf[16])
{
    int i = 0;
    buf[0] = '\'';
    for (i = 0; i < 4; i++) {
        unsigned c = (tag >> (8 * i)) & 0xffu;
        if (c < 0x20u || c > 0x7eu || c == '\'' || c == '\\') {
            gr_error e;
            (void)gr_error_set(&e, GR_OK, "0x%08x", (unsigned)tag);
            memcpy(buf, e.msg, 11);
            return buf;
        }
        buf[1 + i] = (char)c;
    }
    buf[5] = '\'';
    buf[6] = '\0';
    return buf;
}

/* ---- the caller's sections ---------------------------------------------------------- */

/* Checks n, secs, the counts and (need_data) the buffers; *total gets the
 * number of floats. Reports as an ERROR outcome. */
gr_status gr__cache_check_sections(const gr_cache_section *secs, int n, int need_data, uint64_t *total,
                                const char *name, gr_cache_result *why, gr_error *err)
{
    int i = 0;
    *total = 0;
    if (n < 0 || n > GR_CACHE_MAX_SECTIONS) {
        return fail(err, why, GR_CACHE_ERROR, GR_ERANGE, name, "%d sections (limit %d)", n,
                    GR_CACHE_MAX_SECTIONS);
    }
    if (secs == NULL && n > 0) {
        return fail(err, why, GR_CACHE_ERROR, GR_EINVAL, name, "no sections given");
    }
    for (i = 0; i < n; i++) {
        uint64_t c = secs[i].count;
        if (c > GR_CACHE_MAX_FLOATS - *total) {
            return fail(err, why, GR_CACHE_ERROR, GR_ERANGE, name,
                        "sections hold more than %" PRIu64 " floats", (uint64_t)GR_CACHE_MAX_FLOATS);
        }
        *total += c;
        if (need_data && c > 0 && secs[i].data == NULL) {
            char t[16];
            return fail(err, why, GR_CACHE_ERROR, GR_EINVAL, name, "section %d (%s) has no buffer", i,
                        tag_str(secs[i].tag, t));
        }
    }
    return GR_OK;
}

/* ---- encoding ------------------------------------------------------------------------- */

size_t gr_cache_encoded_size(const gr_cache_section *secs, int n)
{
    uint64_t total = 0, len = 0;
    if (gr__cache_check_sections(secs, n, 0, &total, "cache", NULL, NULL) != GR_OK) {
        return 0;
    }
    len = file_len((uint64_t)n, total);
    if (len > (uint64_t)SIZE_MAX) {
        return 0;
    }
    return (size_t)len;
}

gr_status gr__cache_encode(const char *name, uint64_t key, const gr_cache_section *secs, int n,
                        unsigned char *out, size_t cap, gr_error *err)
{
    crc_table tab;
    uint64_t total = 0, len = 0, hlen = 0;
    unsigned char *p = NULL;
    int i = 0;
    gr_status st = gr__cache_check_sections(secs, n, 1, &total, name, NULL, err);
    if (st != GR_OK) {
        return st;
    }
    len = file_len((uint64_t)n, total);
    if (len > (uint64_t)SIZE_MAX) {
        return fail(err, NULL, GR_CACHE_ERROR, GR_ERANGE, name, "%" PRIu64 " bytes do not fit in memory",
                    len);
    }
    if (out == NULL || cap < (size_t)len) {
        return fail(err, NULL, GR_CACHE_ERROR, GR_ERANGE, name, "buffer of %zu bytes, the cache needs %zu",
                    (out == NULL) ? (size_t)0 : cap, (size_t)len);
    }
    /* The floats first: refuse a non-finite one before writing anything. */
    for (i = 0; i < n; i++) {
        uint64_t j = 0;
        for (j = 0; j < secs[i].count; j++) {
            if (!bits_finite(float_bits(secs[i].data[j]))) {
                char t[16];
                return fail(err, NULL, GR_CACHE_ERROR, GR_EINVAL, name,
                            "float %" PRIu64 " of section %d (%s) is not finite", j, i,
                            tag_str(secs[i].tag, t));
            }
        }
    }
    crc_init(&tab);
    memcpy(out, cache_magic, sizeof cache_magic);
    put32(out + 8, GR_CACHE_FORMAT_VERSION);
    put32(out + 12, BOM);
    put64(out + 16, key);
    put64(out + 24, len);
    put32(out + 32, (uint32_t)n);
    put32(out + 36, 0);
    p = out + FIXED_LEN;
    for (i = 0; i < n; i++) {
        put32(p, secs[i].tag);
        put32(p + 4, 0);
        put64(p + 8, secs[i].count);
        p += ENTRY_LEN;
    }
    hlen = header_len((uint64_t)n) - CRC_LEN;
    put64(p, crc_update(&tab, 0, out, (size_t)hlen));
    p += CRC_LEN;
    for (i = 0; i < n; i++) {
        uint64_t j = 0;
        for (j = 0; j < secs[i].count; j++) {
            put32(p, float_bits(secs[i].data[j]));
            p += 4;
        }
    }
    put64(p, crc_update(&tab, 0, out, (size_t)(len - CRC_LEN)));
    return GR_OK;
}

gr_status gr_cache_encode(uint64_t key, const gr_cache_section *secs, int n, unsigned char *out,
                          size_t cap, gr_error *err)
{
    return gr__cache_encode("cache", key, secs, n, out, cap, err);
}

/* ---- reading ---------------------------------------------------------------------------- */

/* Reads up to n bytes (fewer only at the end or on an error). */
static size_t source_read(gr__cache_source *s, unsigned char *buf, size_t n)
{
    size_t got = 0;
    if (s->mem != NULL) {
        uint64_t avail = s->len - s->pos;
        got = ((uint64_t)n < avail) ? n : (size_t)avail;
        memcpy(buf, s->mem + s->pos, got);
    } else {
        got = s->read(s, buf, n);
    }
    s->pos += got;
    return got;
}

/* A short read: the file shrank under us, or the system failed. */
static gr_status short_read(const gr__cache_source *s, const char *name, gr_cache_result *why,
                            gr_error *err)
{
    if (s->io_error != NULL) {
        return fail(err, why, GR_CACHE_ERROR, GR_EIO, name, "read error: %s", s->io_error);
    }
    return fail(err, why, GR_CACHE_CORRUPT, GR_EFORMAT, name, "truncated at byte %" PRIu64, s->pos);
}

gr_status gr__cache_check(gr__cache_source *s, const char *name, uint64_t key, gr_cache_section *secs, int n,
                       gr_cache_result *why, gr_error *err)
{
    unsigned char hdr[MAX_HEADER];
    unsigned char buf[CHUNK];
    crc_table tab;
    uint64_t want_total = 0, total = 0, size = 0, file_key = 0, crc = 0;
    uint64_t bad_at = 0;
    uint32_t version = 0, nsec = 0, hlen = 0, i = 0;
    int bad_sec = -1;
    size_t want = 0, got = 0;
    char t1[16], t2[16];
    gr_status st = gr__cache_check_sections(secs, n, 1, &want_total, name, why, err);

    if (st != GR_OK) {
        return st;
    }
    if (s->len == 0) {
        return fail(err, why, GR_CACHE_CORRUPT, GR_EFORMAT, name, "empty file");
    }
    /* The fixed part; the magic, version and mark are judged on what there is. */
    want = (s->len < FIXED_LEN) ? (size_t)s->len : FIXED_LEN;
    got = source_read(s, hdr, want);
    if (got < want && s->io_error != NULL) {
        return short_read(s, name, why, err);
    }
    if (memcmp(hdr, cache_magic, (got < sizeof cache_magic) ? got : sizeof cache_magic) != 0) {
        return fail(err, why, GR_CACHE_FOREIGN, GR_EFORMAT, name, "not a grotto cache");
    }
    if (got < 12) {
        return short_read(s, name, why, err);
    }
    version = get32(hdr + 8);
    if (version != GR_CACHE_FORMAT_VERSION) {
        return fail(err, why, GR_CACHE_VERSION, GR_EFORMAT, name,
                    "version %" PRIu32 ", this grotto reads %d", version, GR_CACHE_FORMAT_VERSION);
    }
    if (got < 16) {
        return short_read(s, name, why, err);
    }
    if (get32(hdr + 12) != BOM) {
        return fail(err, why, GR_CACHE_CORRUPT, GR_EFORMAT, name,
                    "byte order mark 0x%08" PRIx32 ", expected 0x%08" PRIx32, get32(hdr + 12),
                    (uint32_t)BOM);
    }
    if (got < FIXED_LEN) {
        return short_read(s, name, why, err);
    }
    nsec = get32(hdr + 32);
    if (nsec > GR_CACHE_MAX_SECTIONS) {
        return fail(err, why, GR_CACHE_CORRUPT, GR_EFORMAT, name,
                    "%" PRIu32 " sections, the limit is %d", nsec, GR_CACHE_MAX_SECTIONS);
    }
    /* The section table and the header checksum. */
    hlen = (uint32_t)header_len(nsec);
    want = hlen - FIXED_LEN;
    if (source_read(s, hdr + FIXED_LEN, want) < want) {
        return short_read(s, name, why, err);
    }
    crc_init(&tab);
    if (crc_update(&tab, 0, hdr, hlen - CRC_LEN) != get64(hdr + hlen - CRC_LEN)) {
        return fail(err, why, GR_CACHE_CORRUPT, GR_EFORMAT, name, "header checksum mismatch");
    }
    /* The header is as written; still, a crafted one must be consistent. */
    if (get32(hdr + 36) != 0) {
        return fail(err, why, GR_CACHE_CORRUPT, GR_EFORMAT, name, "reserved field at byte 36 is not zero");
    }
    for (i = 0; i < nsec; i++) {
        const unsigned char *e = hdr + FIXED_LEN + (i * ENTRY_LEN);
        uint64_t c = get64(e + 8);
        if (get32(e + 4) != 0) {
            return fail(err, why, GR_CACHE_CORRUPT, GR_EFORMAT, name,
                        "reserved field at byte %" PRIu32 " is not zero", FIXED_LEN + (i * ENTRY_LEN) + 4);
        }
        if (c > GR_CACHE_MAX_FLOATS - total) {
            return fail(err, why, GR_CACHE_CORRUPT, GR_EFORMAT, name,
                        "sections hold more than %" PRIu64 " floats", (uint64_t)GR_CACHE_MAX_FLOATS);
        }
        total += c;
    }
    size = get64(hdr + 24);
    if (size != file_len(nsec, total)) {
        return fail(err, why, GR_CACHE_CORRUPT, GR_EFORMAT, name,
                    "header says %" PRIu64 " bytes, its sections make %" PRIu64, size,
                    file_len(nsec, total));
    }
    if (s->len < size) {
        return fail(err, why, GR_CACHE_CORRUPT, GR_EFORMAT, name,
                    "truncated at byte %" PRIu64 " of %" PRIu64, s->len, size);
    }
    if (s->len > size) {
        return fail(err, why, GR_CACHE_CORRUPT, GR_EFORMAT, name,
                    "%" PRIu64 " bytes after the end at byte %" PRIu64, s->len - size, size);
    }
    /* An intact cache: is it the one wanted? */
    file_key = get64(hdr + 16);
    if (file_key != key) {
        return fail(err, why, GR_CACHE_STALE, GR_EFORMAT, name,
                    "written for other inputs (key %016" PRIx64 ", expected %016" PRIx64 ")", file_key,
                    key);
    }
    if (nsec != (uint32_t)n) {
        return fail(err, why, GR_CACHE_STALE, GR_EFORMAT, name,
                    "%" PRIu32 " sections, expected %d", nsec, n);
    }
    for (i = 0; i < nsec; i++) {
        const unsigned char *e = hdr + FIXED_LEN + (i * ENTRY_LEN);
        if (get32(e) != secs[i].tag || get64(e + 8) != secs[i].count) {
            return fail(err, why, GR_CACHE_STALE, GR_EFORMAT, name,
                        "section %" PRIu32 " is %s with %" PRIu64 " floats, expected %s with %" PRIu64,
                        i, tag_str(get32(e), t1), get64(e + 8), tag_str(secs[i].tag, t2),
                        secs[i].count);
        }
    }
    /* The floats, into the caller's buffers (counts equal: checked above). */
    crc = crc_update(&tab, 0, hdr, hlen);
    for (i = 0; i < nsec; i++) {
        uint64_t j = 0, count = secs[i].count;
        float *dst = secs[i].data;
        while (j < count) {
            uint64_t left = count - j;
            size_t k = 0, m = (left < CHUNK / 4u) ? (size_t)left : (size_t)(CHUNK / 4u);
            if (source_read(s, buf, 4u * m) < 4u * m) {
                return short_read(s, name, why, err);
            }
            crc = crc_update(&tab, crc, buf, 4u * m);
            for (k = 0; k < m; k++) {
                uint32_t u = get32(buf + (4u * k));
                if (!bits_finite(u) && bad_sec < 0) {
                    bad_sec = (int)i;
                    bad_at = j + k;
                }
                dst[j + k] = bits_float(u);
            }
            j += m;
        }
    }
    if (source_read(s, buf, CRC_LEN) < CRC_LEN) {
        return short_read(s, name, why, err);
    }
    if (get64(buf) != crc) {
        return fail(err, why, GR_CACHE_CORRUPT, GR_EFORMAT, name, "checksum mismatch");
    }
    if (bad_sec >= 0) {
        return fail(err, why, GR_CACHE_CORRUPT, GR_EFORMAT, name,
                    "non-finite float %" PRIu64 " in section %d (%s)", bad_at, bad_sec,
                    tag_str(secs[bad_sec].tag, t1));
    }
    if (why != NULL) {
        *why = GR_CACHE_OK;
    }
    return GR_OK;
}

gr_status gr_cache_parse(const unsigned char *data, size_t len, const char *name, uint64_t key,
                         gr_cache_section *secs, int n, gr_cache_result *why, gr_error *err)
{
    gr__cache_source s;
    static const unsigned char none[1] = {0};
    if (name == NULL) {
        name = "cache";
    }
    if (data == NULL && len > 0) {
        return fail(err, why, GR_CACHE_ERROR, GR_EINVAL, name, "no data given");
    }
    memset(&s, 0, sizeof s);
    s.mem = (data != NULL) ? data : none;
    s.len = len;
    return gr__cache_check(&s, name, key, secs, n, why, err);
}

