/*
 * sequence.c - the Sobol, Owen-scrambled Sobol and counter-based random
 * sequences of synthpipe/sequence.h.  See docs/sequences.md.
 *
 * Sobol points
 * ------------
 * Dimension d has 32 direction numbers v_1 .. v_32 (stored 0-based as
 * v[0..31]), v_j = m_j << (32 - j), where m_1 .. m_s are the Joe-Kuo initial
 * values of sobol_table.c and, for j > s, the Bratley-Fox recurrence over the
 * primitive polynomial x^s + a_1 x^(s-1) + ... + a_(s-1) x + 1:
 *
 *     m_j = 2 a_1 m_(j-1) ^ 4 a_2 m_(j-2) ^ ... ^ 2^(s-1) a_(s-1) m_(j-s+1)
 *           ^ 2^s m_(j-s) ^ m_(j-s)
 *
 * Dimension 0 is the van der Corput sequence (all m_j = 1).
 *
 * ORDER.  Point i is the XOR of v_(j+1) over the set bits j of the Gray code
 * g(i) = i ^ (i >> 1):
 *
 *     x_d(i) = XOR { v_d[j] : bit j of (i ^ (i >> 1)) is set }
 *
 * This is the ordering of scipy.stats.qmc.Sobol (and of Bratley-Fox and of
 * Joe and Kuo's reference generator), which is what makes the sequence
 * bit-exact with scipy row by row: scipy's row 2 is (0.75, 0.25, ...), the
 * point of Gray code 3.  The first 2^k points are the same set as in the
 * "binary" ordering (g is a bijection of [0, 2^k)), so every (t,m,s)-net
 * property is unaffected.
 *
 * Iteration: g(i) and g(i + 1) differ in exactly one bit, bit c = the number
 * of trailing zeros of i + 1 (= the number of trailing ones of i), so
 *
 *     x_d(i + 1) = x_d(i) ^ v_d[ctz(i + 1)]
 *
 * i.e. one XOR per coordinate per point, and sp_sequence_next() returns
 * exactly point(i), point(i + 1), ... in index order, the same values as the
 * random access functions.  The direction numbers are stored bit-major
 * (v[j * dims + d]) so that a step is one contiguous vectorisable XOR of two
 * rows, and random access XORs popcount(g(i)) rows.
 *
 * Indices are 0 .. 2^32 - 1 (32 bits of direction numbers).
 *
 * Owen scrambling (Burley 2020, "Practical Hash-based Owen Scrambling",
 * JCGT 9(4)) with the improved Laine-Karras style hash of N. Vegdahl
 * ("Building a Better LK Hash", 2021):
 *
 *     dimseed_d = (uint32_t) sp__hash64(seed ^ sp__hash64(d + 1))
 *     y = reverse(x); y ^= y * 0x3d20adea; y += dimseed; y *= (dimseed >> 16) | 1;
 *     y ^= y * 0x05526c56; y ^= y * 0x53a22864; scrambled = reverse(y)
 *
 * In the reversed domain every step changes bit k by a function of bits < k
 * only (multiplying by an even constant, adding, multiplying by an odd
 * constant), i.e. after reversing back, digit k of the result is digit k of
 * the input flipped by a function of the more significant digits: a nested
 * uniform (Owen) scramble, which keeps the net's stratification.
 *
 * Random: u_d(i) = high 32 bits of sp__hash64(seed ^ sp__hash64((i << 32) | d)).
 * Since i < 2^32 and d < 2^32 the key is injective and sp__hash64 is a
 * bijection, so for one seed all (i, d) give distinct 64-bit hashes.
 */
#include <stdlib.h>
#include <string.h>

#include "dataset/sequence_internal.h"
#include "synthpipe/sequence.h"

/* The generated table (sobol_table.c). */
extern const uint32_t sp__sobol_table_dims;
extern const uint32_t sp__sobol_m_count;
extern const uint8_t sp__sobol_degree[];
extern const uint32_t sp__sobol_a[];
extern const uint32_t sp__sobol_m_offset[];
extern const uint32_t sp__sobol_m[];

#define SP__SOBOL_BITS 32
#define SP__INDEX_LIMIT (UINT64_C(1) << 32) /* first unsupported index */

struct sp_sequence {
    sp_sequence_kind kind;
    uint32_t dims;
    uint64_t seed;
    uint32_t *v;        /* Sobol: v[j * dims + d], j = 0..31; NULL for RANDOM */
    uint32_t *dimseed;  /* Owen: per-dimension scramble seed; NULL otherwise */
    uint32_t *cur;      /* Sobol: the unscrambled point at the cursor */
    uint64_t cursor;    /* next index sp_sequence_next() returns */
};

uint64_t sp__hash64(uint64_t x)
{
    /* splitmix64's output function (Steele, Lea & Flood 2014), i.e.
     * Stafford's "Mix13" variant of the MurmurHash3 finalizer.  A bijection
     * of the 64-bit integers; sp__hash64(0) == 0. */
    x = (x ^ (x >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    x = (x ^ (x >> 27)) * UINT64_C(0x94d049bb133111eb);
    return x ^ (x >> 31);
}

static inline uint32_t reverse_bits32(uint32_t x)
{
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
    return (x >> 16) | (x << 16);
}

static inline uint32_t owen_scramble(uint32_t value, uint32_t seed)
{
    uint32_t x = reverse_bits32(value);
    x ^= x * 0x3d20adeau;
    x += seed;
    x *= (seed >> 16) | 1u;
    x ^= x * 0x05526c56u;
    x ^= x * 0x53a22864u;
    return reverse_bits32(x);
}

uint32_t sp__owen_scramble_u32(uint32_t value, uint32_t seed)
{
    return owen_scramble(value, seed);
}

static uint32_t dimension_seed(uint64_t seed, uint32_t dim)
{
    return (uint32_t)sp__hash64(seed ^ sp__hash64((uint64_t)dim + 1u));
}

static inline uint32_t random_u32(uint64_t seed, uint64_t index, uint32_t dim)
{
    uint64_t key = (index << 32) | dim;
    return (uint32_t)(sp__hash64(seed ^ sp__hash64(key)) >> 32);
}

static inline unsigned ctz64(uint64_t x) /* x != 0 */
{
#if defined(__GNUC__)
    return (unsigned)__builtin_ctzll(x);
#else
    unsigned n = 0;
    while (!(x & 1u)) {
        x >>= 1;
        n++;
    }
    return n;
#endif
}

/* The 32 direction numbers of dimension d, v[j] = m_(j+1) << (31 - j). */
static void direction_numbers(uint32_t d, uint32_t v[SP__SOBOL_BITS])
{
    uint32_t m[SP__SOBOL_BITS + 1]; /* m[1..32], m_j < 2^j */
    unsigned s = sp__sobol_degree[d];
    if (s == 0) {
        for (unsigned j = 1; j <= SP__SOBOL_BITS; j++)
            m[j] = 1;
    } else {
        const uint32_t *init = sp__sobol_m + sp__sobol_m_offset[d];
        uint32_t a = sp__sobol_a[d];
        for (unsigned j = 1; j <= s && j <= SP__SOBOL_BITS; j++)
            m[j] = init[j - 1];
        for (unsigned j = s + 1; j <= SP__SOBOL_BITS; j++) {
            /* 2^s m_(j-s) ^ m_(j-s); the shifted-out bits are beyond bit 32
             * and do not matter (m_j < 2^j <= 2^32). */
            uint32_t x = m[j - s] ^ (uint32_t)((uint64_t)m[j - s] << s);
            for (unsigned k = 1; k < s; k++) {
                /* a_k is bit (s-1-k) of a */
                if ((a >> (s - 1 - k)) & 1u)
                    x ^= m[j - k] << k;
            }
            m[j] = x;
        }
    }
    for (unsigned j = 1; j <= SP__SOBOL_BITS; j++)
        v[j - 1] = m[j] << (SP__SOBOL_BITS - j);
}

sp_status sp_sequence_new(sp_sequence_kind kind, uint32_t dims, uint64_t seed,
                          sp_sequence **out)
{
    if (!out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    if (kind != SP_SEQUENCE_SOBOL && kind != SP_SEQUENCE_SOBOL_OWEN &&
        kind != SP_SEQUENCE_RANDOM)
        return SP_ERROR_INVALID_ARGUMENT;
    if (dims == 0)
        return SP_ERROR_INVALID_ARGUMENT;
    if (kind != SP_SEQUENCE_RANDOM &&
        (dims > SP_SOBOL_MAX_DIMENSIONS || dims > sp__sobol_table_dims))
        return SP_ERROR_OUT_OF_RANGE;

    sp_sequence *seq = calloc(1, sizeof *seq);
    if (!seq)
        return SP_ERROR_OUT_OF_MEMORY;
    seq->kind = kind;
    seq->dims = dims;
    seq->seed = kind == SP_SEQUENCE_SOBOL ? 0 : seed;
    if (kind != SP_SEQUENCE_RANDOM) {
        seq->v = malloc((size_t)dims * SP__SOBOL_BITS * sizeof *seq->v);
        seq->cur = calloc(dims, sizeof *seq->cur);
        if (kind == SP_SEQUENCE_SOBOL_OWEN)
            seq->dimseed = malloc((size_t)dims * sizeof *seq->dimseed);
        if (!seq->v || !seq->cur ||
            (kind == SP_SEQUENCE_SOBOL_OWEN && !seq->dimseed)) {
            sp_sequence_free(seq);
            return SP_ERROR_OUT_OF_MEMORY;
        }
        for (uint32_t d = 0; d < dims; d++) {
            uint32_t v[SP__SOBOL_BITS];
            direction_numbers(d, v);
            for (unsigned j = 0; j < SP__SOBOL_BITS; j++)
                seq->v[(size_t)j * dims + d] = v[j];
            if (seq->dimseed)
                seq->dimseed[d] = dimension_seed(seed, d);
        }
    }
    *out = seq;
    return SP_OK;
}

void sp_sequence_free(sp_sequence *seq)
{
    if (!seq)
        return;
    free(seq->v);
    free(seq->dimseed);
    free(seq->cur);
    free(seq);
}

uint32_t sp_sequence_dimensions(const sp_sequence *seq)
{
    return seq ? seq->dims : 0;
}

/* Coordinates d0 .. d0+n-1 of the unscrambled Sobol point of index i
 * (< 2^32) into out[0..n-1]. */
static void sobol_range(const sp_sequence *seq, uint64_t index, uint32_t d0,
                        uint32_t n, uint32_t *restrict out)
{
    uint64_t g = index ^ (index >> 1);
    memset(out, 0, (size_t)n * sizeof *out);
    while (g) {
        unsigned j = ctz64(g);
        const uint32_t *restrict row = seq->v + (size_t)j * seq->dims + d0;
        for (uint32_t d = 0; d < n; d++)
            out[d] ^= row[d];
        g &= g - 1;
    }
}

static void sobol_point(const sp_sequence *seq, uint64_t index, uint32_t *out)
{
    sobol_range(seq, index, 0, seq->dims, out);
}

static uint32_t sobol_coordinate(const sp_sequence *seq, uint64_t index,
                                 uint32_t dim)
{
    uint64_t g = index ^ (index >> 1);
    uint32_t x = 0;
    while (g) {
        unsigned j = ctz64(g);
        x ^= seq->v[(size_t)j * seq->dims + dim];
        g &= g - 1;
    }
    return x;
}

static void scramble_point(const sp_sequence *seq, const uint32_t *in,
                           uint32_t *out)
{
    const uint32_t *ds = seq->dimseed;
    for (uint32_t d = 0; d < seq->dims; d++)
        out[d] = owen_scramble(in[d], ds[d]);
}

static void random_point(const sp_sequence *seq, uint64_t index, uint32_t *out)
{
    for (uint32_t d = 0; d < seq->dims; d++)
        out[d] = random_u32(seq->seed, index, d);
}

sp_status sp_sequence_point_u32(const sp_sequence *seq, uint64_t index,
                                uint32_t *out)
{
    if (!seq || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    if (index >= SP__INDEX_LIMIT)
        return SP_ERROR_OUT_OF_RANGE;
    switch (seq->kind) {
    case SP_SEQUENCE_SOBOL:
        sobol_point(seq, index, out);
        break;
    case SP_SEQUENCE_SOBOL_OWEN:
        sobol_point(seq, index, out);
        scramble_point(seq, out, out);
        break;
    case SP_SEQUENCE_RANDOM:
        random_point(seq, index, out);
        break;
    }
    return SP_OK;
}

sp_status sp_sequence_point(const sp_sequence *seq, uint64_t index,
                            double *out)
{
    if (!seq || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    if (index >= SP__INDEX_LIMIT)
        return SP_ERROR_OUT_OF_RANGE;
    /* In blocks through a small buffer, so that no allocation is needed. */
    uint32_t buf[256];
    for (uint64_t b = 0; b < seq->dims; b += 256) {
        uint32_t d0 = (uint32_t)b;
        uint32_t n = seq->dims - d0 < 256 ? seq->dims - d0 : 256;
        switch (seq->kind) {
        case SP_SEQUENCE_SOBOL:
            sobol_range(seq, index, d0, n, buf);
            break;
        case SP_SEQUENCE_SOBOL_OWEN:
            sobol_range(seq, index, d0, n, buf);
            for (uint32_t d = 0; d < n; d++)
                buf[d] = owen_scramble(buf[d], seq->dimseed[d0 + d]);
            break;
        case SP_SEQUENCE_RANDOM:
            for (uint32_t d = 0; d < n; d++)
                buf[d] = random_u32(seq->seed, index, d0 + d);
            break;
        }
        for (uint32_t d = 0; d < n; d++)
            out[d0 + d] = buf[d] * (1.0 / 4294967296.0);
    }
    return SP_OK;
}

sp_status sp_sequence_coordinate(const sp_sequence *seq, uint64_t index,
                                 uint32_t dim, double *out)
{
    if (!seq || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    if (index >= SP__INDEX_LIMIT || dim >= seq->dims)
        return SP_ERROR_OUT_OF_RANGE;
    uint32_t u = 0;
    switch (seq->kind) {
    case SP_SEQUENCE_SOBOL:
        u = sobol_coordinate(seq, index, dim);
        break;
    case SP_SEQUENCE_SOBOL_OWEN:
        u = owen_scramble(sobol_coordinate(seq, index, dim), seq->dimseed[dim]);
        break;
    case SP_SEQUENCE_RANDOM:
        u = random_u32(seq->seed, index, dim);
        break;
    }
    *out = u * (1.0 / 4294967296.0);
    return SP_OK;
}

sp_status sp_sequence_seek(sp_sequence *seq, uint64_t index)
{
    if (!seq)
        return SP_ERROR_INVALID_ARGUMENT;
    if (index >= SP__INDEX_LIMIT)
        return SP_ERROR_OUT_OF_RANGE;
    seq->cursor = index;
    if (seq->cur)
        sobol_point(seq, index, seq->cur);
    return SP_OK;
}

/* Move the cursor from i to i + 1.  For Sobol, the Gray codes of i and i+1
 * differ in bit ctz(i + 1) only, so the new point is the old one XOR one row
 * of direction numbers: one XOR per coordinate, no branch per coordinate. */
static inline void advance(sp_sequence *seq, uint64_t i)
{
    seq->cursor = i + 1;
    if (seq->cur && i + 1 < SP__INDEX_LIMIT) {
        uint32_t dims = seq->dims;
        uint32_t *restrict cur = seq->cur;
        const uint32_t *restrict row = seq->v + (size_t)ctz64(i + 1) * dims;
        for (uint32_t d = 0; d < dims; d++)
            cur[d] ^= row[d];
    }
}

sp_status sp_sequence_next_u32(sp_sequence *seq, uint32_t *out)
{
    if (!seq || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    uint64_t i = seq->cursor;
    if (i >= SP__INDEX_LIMIT)
        return SP_ERROR_OUT_OF_RANGE;
    uint32_t dims = seq->dims;
    switch (seq->kind) {
    case SP_SEQUENCE_SOBOL:
        memcpy(out, seq->cur, (size_t)dims * sizeof *out);
        break;
    case SP_SEQUENCE_SOBOL_OWEN:
        scramble_point(seq, seq->cur, out);
        break;
    case SP_SEQUENCE_RANDOM:
        random_point(seq, i, out);
        break;
    }
    advance(seq, i);
    return SP_OK;
}

sp_status sp_sequence_next(sp_sequence *seq, double *out)
{
    if (!seq || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    uint64_t i = seq->cursor;
    if (i >= SP__INDEX_LIMIT)
        return SP_ERROR_OUT_OF_RANGE;
    uint32_t dims = seq->dims;
    switch (seq->kind) {
    case SP_SEQUENCE_SOBOL:
        for (uint32_t d = 0; d < dims; d++)
            out[d] = seq->cur[d] * (1.0 / 4294967296.0);
        break;
    case SP_SEQUENCE_SOBOL_OWEN:
        for (uint32_t d = 0; d < dims; d++)
            out[d] = owen_scramble(seq->cur[d], seq->dimseed[d]) *
                     (1.0 / 4294967296.0);
        break;
    case SP_SEQUENCE_RANDOM:
        for (uint32_t d = 0; d < dims; d++)
            out[d] = random_u32(seq->seed, i, d) * (1.0 / 4294967296.0);
        break;
    }
    advance(seq, i);
    return SP_OK;
}
