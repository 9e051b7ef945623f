/*
 * synthpipe/sequence.h - the sample sequences behind scene sampling.
 *
 * A dataset of N scenes is N points x_i in [0,1)^n; coordinate d of point i
 * drives the scene parameter bound to d.  Three sequences are provided:
 *
 *   SP_SEQUENCE_SOBOL        the Sobol sequence with the Joe-Kuo
 *                            "new-joe-kuo-6.21201" direction numbers
 *                            (dimension 0 is the van der Corput sequence).
 *                            Without scrambling it is bit-exact with
 *                            scipy.stats.qmc.Sobol(d, scramble=False).
 *   SP_SEQUENCE_SOBOL_OWEN   the same points, nested-uniform (Owen)
 *                            scrambled per dimension by the hash-based
 *                            permutation of Burley (2020), keyed by the seed.
 *   SP_SEQUENCE_RANDOM       independent pseudo-random numbers, a pure
 *                            function of (seed, index, dimension), for
 *                            comparison with the quasi-random sequences.
 *
 * All three give random access: point i is computed directly, so a shard can
 * start anywhere.  sp_sequence_next() iterates consecutive points faster (Gray
 * code order for Sobol: one XOR per coordinate per point, yet the points come
 * out in natural index order i, i+1, ...).
 *
 * Coordinates are 32-bit fixed-point numbers: the value is u / 2^32, so the
 * double returned is exact and lies in [0, 1).  Indices up to 2^32 - 1 are
 * supported.
 *
 * Ownership: an sp_sequence is created by sp_sequence_new() and released by
 * sp_sequence_free().  It is immutable after creation except for its
 * iteration cursor, so one sequence may be used for random access by many
 * threads at once (sp_sequence_point*), while sp_sequence_next() needs one
 * sequence per thread.
 */
#ifndef SYNTHPIPE_SEQUENCE_H
#define SYNTHPIPE_SEQUENCE_H

#include <stdint.h>
#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sp_sequence_kind {
    SP_SEQUENCE_SOBOL = 0,
    SP_SEQUENCE_SOBOL_OWEN = 1,
    SP_SEQUENCE_RANDOM = 2
} sp_sequence_kind;

/* Number of Sobol dimensions for which direction numbers are built in. */
#define SP_SOBOL_MAX_DIMENSIONS 21201u

typedef struct sp_sequence sp_sequence;

/* dims: 1 .. SP_SOBOL_MAX_DIMENSIONS (any positive count for RANDOM).
 * seed: ignored for plain SOBOL. */
sp_status sp_sequence_new(sp_sequence_kind kind, uint32_t dims, uint64_t seed,
                          sp_sequence **out);
void sp_sequence_free(sp_sequence *seq);
uint32_t sp_sequence_dimensions(const sp_sequence *seq);

/* Point `index`, all dims coordinates as 32-bit fixed point (out[d]/2^32). */
sp_status sp_sequence_point_u32(const sp_sequence *seq, uint64_t index,
                                uint32_t *out);
/* The same as doubles in [0,1). */
sp_status sp_sequence_point(const sp_sequence *seq, uint64_t index,
                            double *out);
/* One coordinate of one point. */
sp_status sp_sequence_coordinate(const sp_sequence *seq, uint64_t index,
                                 uint32_t dim, double *out);

/* Iteration: sp_sequence_seek() sets the cursor to `index`; each
 * sp_sequence_next() writes the point at the cursor and advances it. */
sp_status sp_sequence_seek(sp_sequence *seq, uint64_t index);
sp_status sp_sequence_next_u32(sp_sequence *seq, uint32_t *out);
sp_status sp_sequence_next(sp_sequence *seq, double *out);

#ifdef __cplusplus
}
#endif
#endif
