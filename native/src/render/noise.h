/*
 * noise.h - seeded procedural noise for the surface effects (effects.c,
 * docs/effects.md): gradient noise, fBm, turbulence and Worley cells in 3D.
 *
 * Every function is a pure function of its arguments: no global state, no
 * rand(), no tables built at run time.  Lattice points are hashed with 32-bit
 * integer arithmetic (sp__noise_hash3), so a (point, seed) pair gives the same
 * value on every machine that rounds IEEE single precision to nearest (the
 * arithmetic is plain float adds and multiplies; compile without
 * -ffast-math).  Different seeds give decorrelated patterns: the seed enters
 * the lattice hash, not an offset of the point.
 *
 * Coordinates are in "feature units": the lattice spacing is 1, so a caller
 * divides a position in metres by the size of the features it wants.  Lattice
 * coordinates are floor(x) as int32: points beyond |x| ~ 2^31 wrap (and lose
 * float precision long before: keep |x| < 10^6).  Non-finite input gives an
 * unspecified value in the documented range (never a trap).
 *
 * Thread safety: all functions may be called from any number of threads.
 */
#ifndef SP_NOISE_H
#define SP_NOISE_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* A 32-bit hash of a lattice point and a seed (full avalanche: every input
 * bit flips about half of the output bits). */
uint32_t sp__noise_hash3(int32_t x, int32_t y, int32_t z, uint32_t seed);

/* The hash mapped to [0, 1): (hash >> 8) * 2^-24. */
float sp__noise_hash3_unit(int32_t x, int32_t y, int32_t z, uint32_t seed);

/*
 * sp__noise_perlin - Perlin's improved gradient noise (2002: quintic fade,
 * the 12 edge gradients of the cube), seeded.  Range: [-1, 1] (the raw sum,
 * whose largest magnitude is about 1.036, is scaled by 0.965 and clamped:
 * the bound holds exactly).  0 at every lattice point; mean 0; continuous
 * with continuous first derivatives.
 */
float sp__noise_perlin(float x, float y, float z, uint32_t seed);

/* Octaves of fBm / turbulence. */
typedef struct sp__noise_fbm_params {
    int octaves;        /* 1..16 (clamped) */
    float lacunarity;   /* frequency ratio between octaves, > 0; usually 2 */
    float gain;         /* amplitude ratio between octaves, in (0, 1]; usually 0.5 */
} sp__noise_fbm_params;

/*
 * sp__noise_fbm - fractal Brownian motion: sum over octaves i of
 * gain^i * perlin(lacunarity^i * p, seed_i) divided by sum of gain^i, octave
 * i with its own seed derived from seed.  Range: [-1, 1].
 */
float sp__noise_fbm(float x, float y, float z, uint32_t seed, const sp__noise_fbm_params *p);

/*
 * sp__noise_turbulence - as fBm with |perlin| per octave (creases at the
 * zero lines).  Range: [0, 1].
 */
float sp__noise_turbulence(float x, float y, float z, uint32_t seed,
                           const sp__noise_fbm_params *p);

/*
 * sp__noise_worley - Worley (cellular) noise: one feature point per unit
 * cell, at a hashed position inside it.  Distances are Euclidean in feature
 * units and exact: every cell that can hold a nearer point is searched (the
 * 27 cells around p, then those of the 7x7x7 block whose box is nearer than
 * the current F2).  0 <= f1 <= f2; f1 <= sqrt(3), f2 <= sqrt(17)/2 (~2.06).
 * *cell_id: a 32-bit hash of the nearest point's cell and the seed (constant
 * over the point's Voronoi cell).  Any output pointer may be NULL.
 */
void sp__noise_worley(float x, float y, float z, uint32_t seed, float *f1, float *f2,
                      uint32_t *cell_id);

#ifdef __cplusplus
}
#endif

#endif
