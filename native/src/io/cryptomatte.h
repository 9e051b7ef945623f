/*
 * cryptomatte.h - the ids of Cryptomatte (the Cryptomatte specification
 * 1.2.0 of the Cryptomatte committee, Psyop): MurmurHash3_x86_32 of a name
 * and its conversion to the float32 stored in the pixels (libsynthpipe
 * internal).  The layers themselves are written by outputs.c
 * (docs/format-outputs.md).
 */
#ifndef SP_CRYPTOMATTE_H
#define SP_CRYPTOMATTE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* MurmurHash3_x86_32 (Austin Appleby's public-domain hash) of len bytes,
 * the 4-byte blocks read little-endian whatever the host. */
uint32_t sp__murmur3_32(const void *data, size_t len, uint32_t seed);

/* The bits of the float32 id of a hash ("uint32_to_float32"): the hash
 * with its exponent bits (30..23) clamped to 1..254, so the id is never
 * zero, subnormal, infinite or NaN.  What the pixels and the manifest hold. */
uint32_t sp__cryptomatte_bits(uint32_t hash);

/* The float32 id of a name (UTF-8, NUL-terminated): the float whose bits
 * are sp__cryptomatte_bits(sp__murmur3_32(name, strlen(name), 0)). */
float sp__cryptomatte_id(const char *name, uint32_t *bits);

#ifdef __cplusplus
}
#endif
#endif
