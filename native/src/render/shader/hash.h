/*
 * hash.h - Blender's (Cycles 3.4, util/hash.h) hash functions, so that the
 * procedural texture nodes (tex_procedural.h) hash lattice points and cells
 * exactly as Blender does.  Internal (sp__ prefix), header-only: every
 * function is static inline, pure, and thread-safe.
 *
 * The integer hashes are Bob Jenkins' lookup3 "final" (and, for four words,
 * one "mix" then "final") applied to 1..4 32-bit words, with the initial
 * value 0xdeadbeef + (n << 2) + 13 for n words, as Cycles does.  The float
 * variants hash the BIT PATTERN of the floats (so -0.0 and 0.0 hash
 * differently, as in Blender) and map the 32-bit result to [0, 1] by
 * (float)h / (float)0xFFFFFFFF, rounded as C rounds uint32 -> float and float
 * division (so the value 1.0 is possible, as in Blender).
 *
 * The vector-valued variants combine scalar hashes with the extra constant
 * words 1.0 and 2.0 (or permuted components), in Cycles' order:
 *   float  -> float3: (h(k), h(k, 1), h(k, 2))
 *   float2 -> float3: (h(x, y), h(x, y, 1), h(x, y, 2))
 *   float3 -> float3: (h(x, y, z), h(x, y, z, 1), h(x, y, z, 2))
 *   float4 -> float3: (h(x, y, z, w), h(z, x, w, y), h(w, z, y, x))
 *   float2 -> float2: (h(x, y), h(x, y, 1))
 *   float4 -> float4: (h(x, y, z, w), h(w, x, y, z), h(z, w, x, y), h(y, z, w, x))
 * where h(...) is the float hash of that many words.
 */
#ifndef SP_SHADER_HASH_H
#define SP_SHADER_HASH_H

#include <stdint.h>
#include <string.h>

#define SP__HASH_ROT(x, k) (((x) << (k)) | ((x) >> (32 - (k))))

#define SP__HASH_MIX(a, b, c)                                                                  \
    do {                                                                                       \
        a -= c; a ^= SP__HASH_ROT(c, 4); c += b;                                               \
        b -= a; b ^= SP__HASH_ROT(a, 6); a += c;                                               \
        c -= b; c ^= SP__HASH_ROT(b, 8); b += a;                                               \
        a -= c; a ^= SP__HASH_ROT(c, 16); c += b;                                              \
        b -= a; b ^= SP__HASH_ROT(a, 19); a += c;                                              \
        c -= b; c ^= SP__HASH_ROT(b, 4); b += a;                                               \
    } while (0)

#define SP__HASH_FINAL(a, b, c)                                                                \
    do {                                                                                       \
        c ^= b; c -= SP__HASH_ROT(b, 14);                                                      \
        a ^= c; a -= SP__HASH_ROT(c, 11);                                                      \
        b ^= a; b -= SP__HASH_ROT(a, 25);                                                      \
        c ^= b; c -= SP__HASH_ROT(b, 16);                                                      \
        a ^= c; a -= SP__HASH_ROT(c, 4);                                                       \
        b ^= a; b -= SP__HASH_ROT(a, 14);                                                      \
        c ^= b; c -= SP__HASH_ROT(b, 24);                                                      \
    } while (0)

/* ---- integer hashes (Cycles hash_uint, hash_uint2, hash_uint3, hash_uint4) ---- */

static inline uint32_t sp__hash_uint(uint32_t kx)
{
    uint32_t a, b, c;
    a = b = c = 0xdeadbeefu + (1u << 2) + 13u;
    a += kx;
    SP__HASH_FINAL(a, b, c);
    return c;
}

static inline uint32_t sp__hash_uint2(uint32_t kx, uint32_t ky)
{
    uint32_t a, b, c;
    a = b = c = 0xdeadbeefu + (2u << 2) + 13u;
    b += ky;
    a += kx;
    SP__HASH_FINAL(a, b, c);
    return c;
}

static inline uint32_t sp__hash_uint3(uint32_t kx, uint32_t ky, uint32_t kz)
{
    uint32_t a, b, c;
    a = b = c = 0xdeadbeefu + (3u << 2) + 13u;
    c += kz;
    b += ky;
    a += kx;
    SP__HASH_FINAL(a, b, c);
    return c;
}

static inline uint32_t sp__hash_uint4(uint32_t kx, uint32_t ky, uint32_t kz, uint32_t kw)
{
    uint32_t a, b, c;
    a = b = c = 0xdeadbeefu + (4u << 2) + 13u;
    a += kx;
    b += ky;
    c += kz;
    SP__HASH_MIX(a, b, c);
    a += kw;
    SP__HASH_FINAL(a, b, c);
    return c;
}

/* ---- integer hashes mapped to [0, 1] ---- */

static inline float sp__hash_to_unit(uint32_t h) { return (float)h / (float)0xFFFFFFFFu; }

static inline float sp__hash_uint_to_float(uint32_t kx) { return sp__hash_to_unit(sp__hash_uint(kx)); }
static inline float sp__hash_uint2_to_float(uint32_t kx, uint32_t ky)
{
    return sp__hash_to_unit(sp__hash_uint2(kx, ky));
}
static inline float sp__hash_uint3_to_float(uint32_t kx, uint32_t ky, uint32_t kz)
{
    return sp__hash_to_unit(sp__hash_uint3(kx, ky, kz));
}
static inline float sp__hash_uint4_to_float(uint32_t kx, uint32_t ky, uint32_t kz, uint32_t kw)
{
    return sp__hash_to_unit(sp__hash_uint4(kx, ky, kz, kw));
}

/* ---- float hashes (of the bit patterns) ---- */

/* The bits of a float (Cycles __float_as_uint). */
static inline uint32_t sp__float_bits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

static inline float sp__hash_float_to_float(float k) { return sp__hash_uint_to_float(sp__float_bits(k)); }
static inline float sp__hash_float2_to_float(float x, float y)
{
    return sp__hash_uint2_to_float(sp__float_bits(x), sp__float_bits(y));
}
static inline float sp__hash_float3_to_float(float x, float y, float z)
{
    return sp__hash_uint3_to_float(sp__float_bits(x), sp__float_bits(y), sp__float_bits(z));
}
static inline float sp__hash_float4_to_float(float x, float y, float z, float w)
{
    return sp__hash_uint4_to_float(sp__float_bits(x), sp__float_bits(y), sp__float_bits(z),
                                   sp__float_bits(w));
}

/* ---- vector-valued float hashes (see the table at the top) ---- */

static inline void sp__hash_float_to_float3(float k, float out[3])
{
    out[0] = sp__hash_float_to_float(k);
    out[1] = sp__hash_float2_to_float(k, 1.0f);
    out[2] = sp__hash_float2_to_float(k, 2.0f);
}
static inline void sp__hash_float2_to_float3(float x, float y, float out[3])
{
    out[0] = sp__hash_float2_to_float(x, y);
    out[1] = sp__hash_float3_to_float(x, y, 1.0f);
    out[2] = sp__hash_float3_to_float(x, y, 2.0f);
}
static inline void sp__hash_float3_to_float3(float x, float y, float z, float out[3])
{
    out[0] = sp__hash_float3_to_float(x, y, z);
    out[1] = sp__hash_float4_to_float(x, y, z, 1.0f);
    out[2] = sp__hash_float4_to_float(x, y, z, 2.0f);
}
static inline void sp__hash_float4_to_float3(float x, float y, float z, float w, float out[3])
{
    out[0] = sp__hash_float4_to_float(x, y, z, w);
    out[1] = sp__hash_float4_to_float(z, x, w, y);
    out[2] = sp__hash_float4_to_float(w, z, y, x);
}
static inline void sp__hash_float2_to_float2(float x, float y, float out[2])
{
    out[0] = sp__hash_float2_to_float(x, y);
    out[1] = sp__hash_float3_to_float(x, y, 1.0f);
}
static inline void sp__hash_float4_to_float4(float x, float y, float z, float w, float out[4])
{
    out[0] = sp__hash_float4_to_float(x, y, z, w);
    out[1] = sp__hash_float4_to_float(w, x, y, z);
    out[2] = sp__hash_float4_to_float(z, w, x, y);
    out[3] = sp__hash_float4_to_float(y, z, w, x);
}

#endif /* SP_SHADER_HASH_H */
