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
    return fuzz_envmap(gr_hdr_parse, data, size, "fuzz.hdr", 0);
}
