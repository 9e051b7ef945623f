/* pixel_sampler.c - see pixel_sampler.h. */
#include <string.h>

#include "dataset/sequence_internal.h"
#include "render/pixel_sampler.h"

static inline uint32_t reverse_bits32(uint32_t x)
{
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
    return (x >> 16) | (x << 16);
}

/* The hash between the two bit reversals of sp__owen_scramble_u32 (the
 * Laine-Karras style permutation of the library's sequence.c):
 * sp__owen_scramble_u32(v, seed) == reverse(owen_hash(reverse(v), seed)). */
static inline uint32_t owen_hash(uint32_t x, uint32_t seed)
{
    x ^= x * 0x3d20adeau;
    x += seed;
    x *= (seed >> 16) | 1u;
    x ^= x * 0x05526c56u;
    x ^= x * 0x53a22864u;
    return x;
}

sp_status sp__pixel_sampler_init(sp__pixel_sampler *ps, uint64_t seed)
{
    memset(ps, 0, sizeof *ps);
    ps->seed = seed;
    /* The direction numbers, read off the sequence itself: the library's
     * Sobol points are in Gray-code order (docs/sequences.md), point(i) =
     * XOR of v[j] over the bits of i ^ (i >> 1), so v[j] is the point whose
     * Gray code is 1 << j, i.e. point 2^(j+1) - 1. */
    sp_sequence *seq;
    sp_status st = sp_sequence_new(SP_SEQUENCE_SOBOL, 4, 0, &seq);
    if (st != SP_OK)
        return st;
    uint32_t v[32][4];
    for (int j = 0; j < 32 && st == SP_OK; j++)
        st = sp_sequence_point_u32(seq, ((uint64_t)2 << j) - 1, v[j]);
    sp_sequence_free(seq);
    if (st != SP_OK)
        return st;
    /* bit k of byte b of a reversed Gray code is bit 31 - (8b + k) of the
     * Gray code: it selects v[31 - 8b - k], stored reversed */
    for (int b = 0; b < 4; b++)
        for (int x = 0; x < 256; x++)
            for (int d = 0; d < 4; d++) {
                uint32_t acc = 0;
                for (int k = 0; k < 8; k++)
                    if (x & (1 << k))
                        acc ^= reverse_bits32(v[31 - 8 * b - k][d]);
                ps->xor[b][x][d] = acc;
            }
    return SP_OK;
}

void sp__pixel_sampler_free(sp__pixel_sampler *ps)
{
    (void)ps;
}

static void group_seeds(const sp__pixel_sampler *ps, uint32_t pixel, uint32_t group,
                        uint32_t seed[5])
{
    uint64_t key = sp__hash64(ps->seed ^ sp__hash64(((uint64_t)pixel << 20) ^ group));
    seed[0] = (uint32_t)key;
    for (int d = 0; d < 4; d++)
        seed[d + 1] = (uint32_t)(sp__hash64(key + (uint64_t)d + 1) >> 32);
}

static void sample4(const sp__pixel_sampler *ps, const uint32_t seed[5], uint32_t index,
                    float out[4])
{
    /* r = reverse(j), j the shuffled index; the reversed Gray code of j is
     * reverse(j ^ (j >> 1)) = r ^ (r << 1) */
    uint32_t r = owen_hash(reverse_bits32(index), seed[0]);
    uint32_t g = r ^ (r << 1);
    const uint32_t *t0 = ps->xor[0][g & 255], *t1 = ps->xor[1][(g >> 8) & 255];
    const uint32_t *t2 = ps->xor[2][(g >> 16) & 255], *t3 = ps->xor[3][g >> 24];
    for (int d = 0; d < 4; d++) {
        uint32_t u = t0[d] ^ t1[d] ^ t2[d] ^ t3[d]; /* reverse(sobol(j)[d]) */
        uint32_t s = reverse_bits32(owen_hash(u, seed[d + 1]));
        /* 24 bits: the float is exact and strictly below 1 */
        out[d] = (float)(s >> 8) * (1.0f / 16777216.0f);
    }
}

void sp__pixel_sample4(const sp__pixel_sampler *ps, uint32_t pixel, uint32_t index,
                       uint32_t group, float out[4])
{
    uint32_t seed[5];
    group_seeds(ps, pixel, group, seed);
    sample4(ps, seed, index, out);
}

void sp__pixel_seeds_reset(sp__pixel_seeds *c, uint32_t pixel)
{
    c->pixel = pixel;
    c->have = 0;
}

void sp__pixel_sample4_seeded(const sp__pixel_sampler *ps, sp__pixel_seeds *c, uint32_t index,
                              uint32_t group, float out[4])
{
    if (group >= SP__PIXEL_SEED_GROUPS) {
        sp__pixel_sample4(ps, c->pixel, index, group, out);
        return;
    }
    uint64_t bit = (uint64_t)1 << group;
    if (!(c->have & bit)) {
        group_seeds(ps, c->pixel, group, c->seed[group]);
        c->have |= bit;
    }
    sample4(ps, c->seed[group], index, out);
}
