/*
 * fuzz_pfm.c - libFuzzer target for PFM environment maps: gr_pfm_parse
 * through a checking allocator (docs/robustness.md).
 *
 * Checked besides memory safety: on success a size within the documented
 * 32768 x 32768, pixel data the input really holds, every texel finite and
 * >= 0, and the map freed with its allocated size; on failure one line and
 * no memory kept.
 */
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    /* At least one float per texel came from the input ("Pf" grey). */
    return fuzz_envmap(gr_pfm_parse, data, size, "fuzz.pfm", 4u);
}
