/*
 * distribution2d.h - piecewise-constant 1D and 2D distributions for
 * importance sampling (environment maps).  Internal (sp__ prefix).
 *
 * A 1D distribution has n bins of equal width 1/n over [0,1); bin i has the
 * weight f[i] >= 0.  Its density is p(x) = f[i] / mean(f) for x in bin i.
 * The 2D distribution is over [0,1)^2 with nu x nv bins, row-major (row j
 * covers y in [j/nv, (j+1)/nv)): a marginal 1D distribution over the rows
 * (weights = row sums) and one conditional 1D distribution per row.
 *
 * Consistency: the probability of a bin is *defined* as the difference of
 * its two cumulative values as stored (cdf[i+1] - cdf[i], floats), which is
 * exactly the probability that a uniform u in [0,1) selects it.  pdf() and
 * sample() both use it, so they agree exactly, and a bin whose stored
 * probability rounded to 0 has density 0 and is never sampled.
 *
 * Bad weights: negative, NaN and infinite weights count as 0.  When every
 * weight is 0 (a black map), the distribution is uniform (all bins equal).
 * In 2D, a row whose weights are all 0 has probability 0 (and a uniform
 * conditional, never used), unless every row is 0 (then all is uniform).
 *
 * Sampling inverts the cdf: the bin of u is the largest i with
 * cdf[i] <= u.  A guide table (Chen & Asau 1974) speeds the search up
 * without changing its result: guide[k] is the bin of u = k / n, so the bin
 * of any u lies between guide[floor(u n)] and the next entry, a few bins
 * apart unless single bins hold much of the weight.
 *
 * Sampling takes u in [0,1); values outside (and NaN) are clamped into
 * [0, 1 - 2^-24].  Results are deterministic functions of the inputs.
 * The structures are read-only after init: any number of threads may
 * sample one at the same time.
 */
#ifndef SP_DISTRIBUTION2D_H
#define SP_DISTRIBUTION2D_H

#include <stddef.h>
#include "synthpipe/status.h"

typedef struct sp__distribution1d {
    int n;          /* bins, >= 1 */
    float *cdf;     /* n + 1 values, cdf[0] = 0, cdf[n] = 1, non-decreasing */
    int *guide;     /* n + 1 values: the guide table of cdf (see above) */
    double sum;     /* the sum of the (sanitised) weights; 0 for a black input */
} sp__distribution1d;

/* Build from n weights (n >= 1).  Statuses: SP_ERROR_INVALID_ARGUMENT (NULL
 * d or f, n < 1), SP_ERROR_OUT_OF_MEMORY.  On failure *d is zeroed. */
sp_status sp__distribution1d_init(sp__distribution1d *d, const float *f, int n);
/* Free and zero.  NULL and zeroed structs are allowed. */
void sp__distribution1d_free(sp__distribution1d *d);
/* Probability of bin i (0 for i out of range). */
float sp__distribution1d_bin_probability(const sp__distribution1d *d, int i);
/* A bin chosen with its probability; *prob (may be NULL) gets it. */
int sp__distribution1d_sample_discrete(const sp__distribution1d *d, float u, float *prob);
/* A point x in [0,1) with density p(x); *pdf (may be NULL) gets p(x) and
 * *bin (may be NULL) the bin of x.  Within a bin x is linear in u. */
float sp__distribution1d_sample(const sp__distribution1d *d, float u, float *pdf, int *bin);
/* The density at x (x outside [0,1) is clamped into the first/last bin). */
float sp__distribution1d_pdf(const sp__distribution1d *d, float x);

typedef struct sp__distribution2d {
    int nu, nv;             /* columns, rows */
    float *conditional;     /* nv rows of nu + 1 cumulative values each */
    float *marginal;        /* nv + 1 cumulative values over the rows */
    int *conditional_guide; /* the guide tables of the rows (nu + 1 each) */
    int *marginal_guide;    /* the guide table of the marginal (nv + 1) */
    double sum;             /* sum of all sanitised weights (0: black input) */
} sp__distribution2d;

/* Build from nv rows of nu weights (f[j * nu + i], row j, column i).
 * Statuses: SP_ERROR_INVALID_ARGUMENT (NULL pointers, nu or nv < 1),
 * SP_ERROR_OUT_OF_RANGE (nu * nv beyond 2^28 or nu, nv >= 2^24: the bin
 * index of a float sample would not be exact), SP_ERROR_OUT_OF_MEMORY.
 * On failure *d is zeroed. */
sp_status sp__distribution2d_init(sp__distribution2d *d, const float *f, int nu, int nv);
void sp__distribution2d_free(sp__distribution2d *d);
/* Probability of bin (i, j): column i of row j. */
float sp__distribution2d_bin_probability(const sp__distribution2d *d, int i, int j);
/* A point xy in [0,1)^2 from two uniform numbers (u1 picks the row, u2 the
 * column); *pdf (may be NULL) its density w.r.t. area on [0,1)^2, and the bin
 * in *col, *row (may be NULL). */
void sp__distribution2d_sample(const sp__distribution2d *d, float u1, float u2, float xy[2],
                               float *pdf, int *col, int *row);
/* Density at xy (clamped into the unit square). */
float sp__distribution2d_pdf(const sp__distribution2d *d, const float xy[2]);
/* Density of the bin (i, j): its probability * nu * nv. */
float sp__distribution2d_bin_pdf(const sp__distribution2d *d, int i, int j);
/* Heap bytes held. */
size_t sp__distribution2d_bytes(const sp__distribution2d *d);

#endif
