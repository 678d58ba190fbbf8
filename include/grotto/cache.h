/*
 * grotto/cache.h - the byte format of the precomputed fields (docs/cache.md):
 * sections of 32-bit floats under a 64-bit key of the inputs, little-endian,
 * two CRC-64s. Encoding and checking bytes in memory only, freestanding: a
 * board with no file system loads its fields from a blob in flash with
 * gr_cache_parse. The file functions (gr_cache_read, gr_cache_write) are in
 * grotto/io.h.
 */
#ifndef GROTTO_CACHE_H
#define GROTTO_CACHE_H

#include "grotto/core.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One array of the cache: a four-character tag (GR_CACHE_TAG('F','L','O','R')),
 * a count of 32-bit floats, and the caller's buffer of count floats. */
typedef struct gr_cache_section {
    uint32_t tag;
    uint64_t count;
    float *data;
} gr_cache_section;

/* The tag of four characters, first character in the low byte (so the tag's
 * bytes on disk, little-endian, spell the characters in order). */
#define GR_CACHE_TAG(a, b, c, d)                                                                   \
    ((uint32_t)(unsigned char)(a) | ((uint32_t)(unsigned char)(b) << 8) |                          \
     ((uint32_t)(unsigned char)(c) << 16) | ((uint32_t)(unsigned char)(d) << 24))

#define GR_CACHE_FORMAT_VERSION 1     /* the format version this grotto writes and reads */
#define GR_CACHE_MAX_SECTIONS 64      /* sections per file */
#define GR_CACHE_MAX_FLOATS 2147483648ULL /* 2^31 floats per file, all sections together */

/* What gr_cache_read / gr_cache_parse found. Every outcome but GR_CACHE_OK
 * means: recompute (and rewrite the cache); the message says why. */
typedef enum gr_cache_result {
    GR_CACHE_OK = 0,  /* everything matched; the caller's buffers hold the fields */
    GR_CACHE_MISSING, /* no file at path (ENOENT) */
    GR_CACHE_STALE,   /* an intact cache, but of other inputs: key, or sections, differ */
    GR_CACHE_CORRUPT, /* grotto's magic, but truncated, checksum mismatch, bad fields */
    GR_CACHE_VERSION, /* grotto's magic, another format version */
    GR_CACHE_FOREIGN, /* not a grotto cache: its first bytes are not the magic (a
                       * caller may prefer not to overwrite such a file) */
    GR_CACHE_ERROR    /* not checked: the file could not be read (permission, I/O
                       * error, not a regular file) or the arguments are invalid */
} gr_cache_result;

/* The size in bytes of the file gr_cache_encode makes of sections [0, n);
 * 0 if n is outside [0, GR_CACHE_MAX_SECTIONS], secs is NULL with n > 0, the
 * counts add up to more than GR_CACHE_MAX_FLOATS, or the size does not fit
 * in a size_t. */
GR_API size_t gr_cache_encoded_size(const gr_cache_section *secs, int n);

/* Encodes sections [0, n) with key into out[0 .. cap). GR_ERANGE if cap is
 * smaller than gr_cache_encoded_size or a limit above is exceeded; GR_EINVAL
 * for NULL data with a nonzero count or a non-finite float (named in the
 * message): a cache holds finite floats only. Pure: no file access. */
GR_API gr_status gr_cache_encode(uint64_t key, const gr_cache_section *secs, int n,
                                 unsigned char *out, size_t cap, gr_error *err);

/* Checks the bytes data[0 .. len) and copies their floats into the caller's
 * sections [0, n), which name the expected tags and counts in order.
 * GR_OK with *why = GR_CACHE_OK only if everything matches: magic, version,
 * byte order mark, both checksums, lengths, key, the number of sections and
 * each one's tag and count, and every float is finite. Otherwise *why says
 * what was found, err has one line "NAME: ..." (docs/cache.md lists them;
 * name NULL: "cache"), the status is GR_EFORMAT (STALE, CORRUPT, VERSION,
 * FOREIGN) or GR_EINVAL / GR_ERANGE (ERROR: bad arguments), and the
 * buffers are in an unspecified state. No allocation; no byte is written
 * outside the caller's sections, whatever data holds. Never
 * GR_CACHE_MISSING. why may be NULL. */
GR_API gr_status gr_cache_parse(const unsigned char *data, size_t len, const char *name,
                                uint64_t key, gr_cache_section *secs, int n, gr_cache_result *why,
                                gr_error *err);

/* The CRC-64 of the cache format (CRC-64/XZ: ECMA-182 polynomial, reflected,
 * initial value and final xor all ones) of p[0 .. n), continued from crc
 * (start with 0; "123456789" gives 0x995dc9bbdf1939fa). */
GR_API uint64_t gr_cache_crc64(uint64_t crc, const void *p, size_t n);

#ifdef __cplusplus
}
#endif
#endif /* GROTTO_CACHE_H */
