/*
 * pixel_sampler.h - the renderer's per-pixel sample numbers.
 *
 * Sample i of pixel p draws its dimensions in groups of four from the first
 * four dimensions of the Sobol sequence, Owen-scrambled, with the sample
 * index itself Owen-scrambled ("shuffled") per pixel and group, after
 * Burley, "Practical Hash-based Owen Scrambling" (JCGT 2020).  Every pixel
 * and every group of four dimensions is decorrelated from the others, each
 * group keeps the stratification of the 4D Sobol points, and the value is a
 * pure function of (seed, pixel, sample, dimension): the image does not
 * depend on the thread count or on the order in which pixels are rendered.
 *
 * The definition, with the library's sp__hash64 and sp__owen_scramble_u32
 * (synthpipe/sequence.h) and the 4D Sobol point sobol(i) in Gray-code order
 * (docs/sequences.md):
 *     key   = sp__hash64(seed ^ sp__hash64((pixel << 20) ^ group))
 *     j     = sp__owen_scramble_u32(index, (uint32_t)key)
 *     s_d   = sp__owen_scramble_u32(sobol(j)[d],
 *                                  (uint32_t)(sp__hash64(key + d + 1) >> 32))
 *     out_d = (s_d >> 8) / 2^24
 * The seeds depend on the pixel and group only: sp__pixel_seeds keeps them
 * for the samples of one pixel.  The computation works on bit-reversed
 * values (the scramble is a hash between two bit reversals), with the Sobol
 * direction numbers XORed a byte of the shuffled index at a time from
 * tables; the result is the definition's, bit for bit (test_pixel_sampler).
 *
 * Ownership: sp__pixel_sampler_init() fills a caller-owned struct, released
 * by sp__pixel_sampler_free().  Immutable afterwards: many threads may read
 * one sampler at once (each with its own sp__pixel_seeds).
 */
#ifndef SP_PIXEL_SAMPLER_H
#define SP_PIXEL_SAMPLER_H

#include <stdint.h>

#include "synthpipe/sequence.h"

typedef struct sp__pixel_sampler {
    /* xor[b][x][d]: the XOR of the direction numbers of Sobol dimension d
     * (bit-reversed) selected by the bits of byte value x at byte b of a
     * bit-reversed Gray code */
    uint32_t xor[4][256][4];
    uint64_t seed;
} sp__pixel_sampler;

sp_status sp__pixel_sampler_init(sp__pixel_sampler *ps, uint64_t seed);
void sp__pixel_sampler_free(sp__pixel_sampler *ps);

/* Four coordinates in [0,1): dimensions 4*group .. 4*group+3 of sample
 * `index` of pixel `pixel` (y * width + x). */
void sp__pixel_sample4(const sp__pixel_sampler *ps, uint32_t pixel, uint32_t index,
                       uint32_t group, float out[4]);

/* The seeds of the first groups of one pixel, computed when first used. */
#define SP__PIXEL_SEED_GROUPS 64
typedef struct sp__pixel_seeds {
    uint32_t pixel;
    uint64_t have;                           /* bit g: group g computed */
    uint32_t seed[SP__PIXEL_SEED_GROUPS][5]; /* index scramble, then 4 dims */
} sp__pixel_seeds;

/* Start the seeds of pixel `pixel` (none computed yet). */
void sp__pixel_seeds_reset(sp__pixel_seeds *c, uint32_t pixel);
/* sp__pixel_sample4(ps, c->pixel, index, group, out), bit for bit, with
 * the seeds kept in c. */
void sp__pixel_sample4_seeded(const sp__pixel_sampler *ps, sp__pixel_seeds *c, uint32_t index,
                              uint32_t group, float out[4]);

#endif
