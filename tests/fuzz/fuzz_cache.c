/*
 * fuzz_cache.c - libFuzzer target for the precompute cache file:
 * gr_cache_parse (src/io/cache.c, docs/cache.md; docs/robustness.md).
 *
 * Random bytes almost never carry a valid CRC-64, so every input is parsed
 * three ways:
 *  1. as it is, against the sections of the seed corpus (key KEY, 'FLOR' with
 *     12 floats and 'VOLU' with 8): the magic, version and length checks and
 *     the checksum comparisons;
 *  2. with both checksums recomputed (the header checksum at 40 + 16 n for
 *     the n the input's header holds, the file checksum over everything but
 *     the last 8 bytes), against the same fixed sections: the header field
 *     checks and the stale-section checks behind the header checksum;
 *  3. the same refreshed bytes against sections read from the input's own
 *     header (its key, tags and counts, when the counts fit in the input):
 *     the data path behind both checksums (floats copied into the caller's
 *     buffers, the non-finite check).
 * Every section buffer is an exactly sized block, so ASan sees any write past
 * a section. Checked besides memory safety: the outcome is consistent (GR_OK
 * exactly when why is GR_CACHE_OK, else a one-line message starting with the
 * name), never MISSING, and an accepted input re-encodes to the same bytes.
 */
#include "fuzz_common.h"

#define KEY 0x0123456789abcdefULL

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}
static uint64_t get64(const uint8_t *p) { return (uint64_t)get32(p) | ((uint64_t)get32(p + 4) << 32); }
static void put64(uint8_t *p, uint64_t v)
{
    int i = 0;
    for (i = 0; i < 8; i++) {
        p[i] = (uint8_t)((v >> (8 * i)) & 0xffu);
    }
}

/* Parses d[0 .. n) against secs; checks the outcome's consistency, and on
 * success that the sections encode back to exactly d. */
static void parse_checked(const uint8_t *d, size_t n, uint64_t key, gr_cache_section *secs, int ns)
{
    gr_error err;
    gr_cache_result why = (gr_cache_result)99;
    gr_status st = GR_OK;
    memset(&err, 0, sizeof err);
    st = gr_cache_parse(d, n, "fuzz.bin", key, secs, ns, &why, &err);
    fuzz_require(why != GR_CACHE_MISSING && why != GR_CACHE_ERROR && (int)why != 99);
    if (st != GR_OK) {
        fuzz_require(why != GR_CACHE_OK);
        fuzz_require(st == GR_EFORMAT);
        fuzz_check_error(st, &err);
        fuzz_require(strncmp(err.msg, "fuzz.bin: ", 10) == 0);
        return;
    }
    fuzz_require(why == GR_CACHE_OK);
    {
        size_t len = gr_cache_encoded_size(secs, ns);
        uint8_t *back = NULL;
        fuzz_require(len == n);
        back = (uint8_t *)malloc(len);
        fuzz_require(back != NULL);
        fuzz_require(gr_cache_encode(key, secs, ns, back, len, &err) == GR_OK);
        fuzz_require(memcmp(back, d, n) == 0);
        free(back);
    }
}

/* The seed corpus's sections, in exactly sized blocks. */
static void parse_fixed(const uint8_t *d, size_t n)
{
    gr_cache_section s[2];
    s[0].tag = GR_CACHE_TAG('F', 'L', 'O', 'R');
    s[0].count = 12;
    s[0].data = (float *)malloc(12 * sizeof(float));
    s[1].tag = GR_CACHE_TAG('V', 'O', 'L', 'U');
    s[1].count = 8;
    s[1].data = (float *)malloc(8 * sizeof(float));
    fuzz_require(s[0].data != NULL && s[1].data != NULL);
    parse_checked(d, n, KEY, s, 2);
    free(s[0].data);
    free(s[1].data);
}

/* The sections the header of d names (n <= 64 and counts within the input
 * only), so that the parse reaches the data. */
static void parse_own(const uint8_t *d, size_t n)
{
    gr_cache_section s[GR_CACHE_MAX_SECTIONS];
    uint32_t ns = 0, i = 0;
    uint64_t total = 0;
    if (n < 40) {
        return;
    }
    ns = get32(d + 32);
    if (ns > GR_CACHE_MAX_SECTIONS || n < 40 + 16 * (size_t)ns) {
        return;
    }
    for (i = 0; i < ns; i++) {
        uint64_t c = get64(d + 40 + 16 * i + 8);
        if (c > n / 4 || total + c > n / 4) {
            return;
        }
        total += c;
    }
    for (i = 0; i < ns; i++) {
        s[i].tag = get32(d + 40 + 16 * i);
        s[i].count = get64(d + 40 + 16 * i + 8);
        s[i].data = (s[i].count > 0) ? (float *)malloc((size_t)s[i].count * sizeof(float)) : NULL;
        fuzz_require(s[i].count == 0 || s[i].data != NULL);
    }
    parse_checked(d, n, get64(d + 16), s, (int)ns);
    for (i = 0; i < ns; i++) {
        free(s[i].data);
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint8_t *d = NULL;
    uint32_t ns = 0;
    size_t h = 0;

    parse_fixed(data, size);

    /* The checksums recomputed for the header the input claims. */
    if (size < 40) {
        return 0;
    }
    ns = get32(data + 32);
    if (ns > GR_CACHE_MAX_SECTIONS) {
        return 0;
    }
    h = 40 + 16 * (size_t)ns;
    if (size < h + 8 + 8) {
        return 0;
    }
    d = (uint8_t *)malloc(size);
    fuzz_require(d != NULL);
    memcpy(d, data, size);
    put64(d + h, gr_cache_crc64(0, d, h));
    put64(d + size - 8, gr_cache_crc64(0, d, size - 8));
    parse_fixed(d, size);
    parse_own(d, size);
    free(d);
    return 0;
}
