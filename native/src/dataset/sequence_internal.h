/*
 * sequence_internal.h - the hashing building blocks of the sequences
 * (sequence.c), shared with the sampler (effect seeds) and the renderer's
 * pixel samples (render/pixel_sampler.c).  Not installed.
 */
#ifndef SP_SEQUENCE_INTERNAL_H
#define SP_SEQUENCE_INTERNAL_H

#include <stdint.h>

/* The Owen scramble of a 32-bit fixed-point coordinate under a 32-bit seed
 * (nested uniform scramble of its binary digits, Burley 2020). */
uint32_t sp__owen_scramble_u32(uint32_t value, uint32_t seed);
/* A 64-bit hash (splitmix64 finalizer), used to derive per-dimension seeds;
 * a bijection of the 64-bit integers, sp__hash64(0) == 0. */
uint64_t sp__hash64(uint64_t x);

#endif
