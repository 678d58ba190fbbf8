/*
 * fuzz_hdr.c - libFuzzer target for Radiance .hdr environment maps:
 * gr_hdr_parse through a checking allocator (docs/robustness.md).
 *
 * Checked besides memory safety: on success a size within the documented
 * 32768 x 32768, every texel finite and >= 0, and the map freed with its
 * allocated size; on failure one line and no memory kept.
 */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    gr_allocator a;
    fuzz_alloc_state as;
    gr_envmap m;
    gr_error err;
    gr_status st = GR_OK;
    size_t i = 0, n = 0;

    fuzz_alloc_init(&a, &as);
    memset(&err, 0, sizeof err);
    st = gr_hdr_parse(data, size, "fuzz.hdr", &a, &m, &err);
    if (st != GR_OK) {
        fuzz_check_error(st, &err);
        fuzz_require(m.rgb == NULL && m.width == 0 && m.height == 0);
        fuzz_require(as.live == 0);
        return 0;
    }
    fuzz_require(m.width >= 1 && m.width <= 32768 && m.height >= 1 && m.height <= 32768);
    n = (size_t)m.width * (size_t)m.height;
    for (i = 0; i < 3u * n; i++) {
        fuzz_require(m.rgb[i] >= 0.0f && m.rgb[i] - m.rgb[i] == 0.0f);
    }
    gr_envmap_free(&m, &a);
    fuzz_require(as.live == 0);
    return 0;
}
