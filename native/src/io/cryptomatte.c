/* cryptomatte.c - see cryptomatte.h. */
#include "io/cryptomatte.h"

#include <string.h>

static uint32_t rotl32(uint32_t x, int r)
{
    return (x << r) | (x >> (32 - r));
}

uint32_t sp__murmur3_32(const void *data, size_t len, uint32_t seed)
{
    const unsigned char *p = data;
    const uint32_t c1 = 0xcc9e2d51u, c2 = 0x1b873593u;
    uint32_t h = seed;
    size_t blocks = len / 4;
    for (size_t i = 0; i < blocks; i++, p += 4) {
        uint32_t k = (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
                     (uint32_t)p[3] << 24;
        k *= c1;
        k = rotl32(k, 15);
        k *= c2;
        h ^= k;
        h = rotl32(h, 13);
        h = h * 5u + 0xe6546b64u;
    }
    uint32_t k = 0;
    switch (len & 3u) {
    case 3:
        k ^= (uint32_t)p[2] << 16;
        /* fall through */
    case 2:
        k ^= (uint32_t)p[1] << 8;
        /* fall through */
    case 1:
        k ^= (uint32_t)p[0];
        k *= c1;
        k = rotl32(k, 15);
        k *= c2;
        h ^= k;
        break;
    default:
        break;
    }
    h ^= (uint32_t)len;
    h ^= h >> 16;
    h *= 0x85ebca6bu;
    h ^= h >> 13;
    h *= 0xc2b2ae35u;
    h ^= h >> 16;
    return h;
}

uint32_t sp__cryptomatte_bits(uint32_t hash)
{
    uint32_t e = (hash >> 23) & 0xffu;
    if (e == 0)
        e = 1;
    else if (e == 255)
        e = 254;
    return (hash & ~(0xffu << 23)) | e << 23;
}

float sp__cryptomatte_id(const char *name, uint32_t *bits)
{
    uint32_t b = sp__cryptomatte_bits(sp__murmur3_32(name, strlen(name), 0));
    if (bits)
        *bits = b;
    float f;
    memcpy(&f, &b, sizeof f);
    return f;
}
