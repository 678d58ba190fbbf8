/*
 * hash.c - 64-bit FNV-1a over bytes (Fowler, Noll, Vo; the offset basis
 * and prime of the published 64-bit variant), for the keys that say
 * whether a cache file was computed from the same inputs. Values are fed
 * low byte first, so a key does not depend on the host's byte order.
 */
#include "grotto/core.h"

uint64_t gr_hash_bytes(uint64_t h, const void *p, size_t n)
{
    const unsigned char *b = (const unsigned char *)p;
    size_t i = 0;
    for (i = 0; i < n; i++) {
        h ^= b[i];
        h *= 0x100000001b3ULL;
    }
    return h;
}

/* The n low bytes of v, least significant first (the same bytes on every
 * machine, whatever its byte order). */
static uint64_t hash_le(uint64_t h, uint64_t v, int n)
{
    unsigned char b[8];
    int i = 0;
    for (i = 0; i < n; i++) {
        b[i] = (unsigned char)((v >> (8 * i)) & 0xffu);
    }
    return gr_hash_bytes(h, b, (size_t)n);
}

uint64_t gr_hash_u64(uint64_t h, uint64_t v) { return hash_le(h, v, 8); }

uint64_t gr_hash_f32(uint64_t h, float x)
{
    union {
        float f;
        uint32_t u;
    } b;
    b.f = x;
    return hash_le(h, b.u, 4);
}

uint64_t gr_hash_f64(uint64_t h, double x)
{
    union {
        double d;
        uint64_t u;
    } b;
    b.d = x;
    return gr_hash_u64(h, b.u);
}
