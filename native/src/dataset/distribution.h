/*
 * distribution.h - mapping a sequence coordinate u in [0,1) to a parameter
 * value.  Internal (sp__ prefix).  See docs/sequences.md.
 *
 * A distribution is a plain struct filled by the caller, then checked and
 * completed by sp__dist_prepare().  The mappings are pure functions of
 * (distribution, u): no state, no allocation, deterministic bit for bit.
 * u is expected in [0,1); values outside (or NaN) are clamped into
 * [0, 1 - 2^-53] first, so the result is always within the distribution's
 * range.
 *
 *   UNIFORM     min + u * (max - min), then clamped into [min, max]
 *               (the clamp only guards against the last-ulp rounding).
 *   LOGUNIFORM  exp(log(min) + u * (log(max) - log(min))), clamped into
 *               [min, max]; needs 0 < min <= max.  The median (u = 0.5) is
 *               sqrt(min * max).
 *   NORMAL      clamp(mean + stddev * PhiInv(u'), min, max) with
 *               u' = u clamped into [2^-33, 1 - 2^-33], so that u = 0 (the
 *               first Sobol point) gives a finite value, mean - 6.33 stddev;
 *               min/max may be -INFINITY/INFINITY (no truncation; note it is
 *               a clamp, i.e. the mass beyond a bound lands on the bound, not
 *               a renormalised truncated normal).
 *   CHOICE      values[sp__choose_index(u, n)]: each of the n values with
 *               probability 1/n.
 *   TABULAR     values[sp__choose_weighted(u, cdf, n)] with cdf the
 *               normalised prefix sums of the weights: value i with
 *               probability weights[i] / sum(weights); a zero weight is never
 *               chosen.
 *   FIXED       value, whatever u.
 */
#ifndef SP_DISTRIBUTION_H
#define SP_DISTRIBUTION_H

#include <stddef.h>
#include "synthpipe/status.h"

typedef enum sp__dist_kind {
    SP__DIST_UNIFORM,
    SP__DIST_CHOICE,
    SP__DIST_TABULAR,
    SP__DIST_NORMAL,
    SP__DIST_LOGUNIFORM,
    SP__DIST_FIXED
} sp__dist_kind;

typedef struct sp__dist {
    sp__dist_kind kind;
    double min, max;        /* uniform, loguniform (min>0), normal clamp bounds (may be -INF/INF) */
    double mean, stddev;    /* normal */
    double value;           /* fixed */
    double *values;         /* choice/tabular: n values (owned) */
    double *weights;        /* tabular: n weights >= 0, sum > 0 (owned); NULL for choice */
    double *cdf;            /* tabular: n cumulative, last exactly 1 (owned, built by sp__dist_prepare) */
    size_t n;
} sp__dist;

/* Check the parameters of d and build what the mapping needs (the cdf of a
 * tabular distribution; any previous cdf is replaced).  Returns 0 when d is
 * usable, -1 with a static reason in *why (when why is not NULL) else, e.g.
 * "weights must not all be zero".  Rules:
 *   uniform:    min, max finite, min <= max, max - min finite
 *   loguniform: min, max finite, 0 < min <= max
 *   normal:     mean finite, stddev finite and >= 0, min <= max (either may
 *               be infinite, neither NaN)
 *   choice:     n > 0 values, all finite
 *   tabular:    n > 0 values, all finite; n weights, finite, >= 0, with a
 *               positive finite sum
 *   fixed:      value finite */
int sp__dist_prepare(sp__dist *d, const char **why);

/* The value for u (see the table above).  d must have been prepared. */
double sp__dist_map(const sp__dist *d, double u);

/* Choice and tabular: the index of the value chosen for u.  0 for the other
 * kinds. */
size_t sp__dist_index(const sp__dist *d, double u);

/* Uniform discrete choice among n (> 0): floor(u * n), clamped into
 * [0, n - 1] (NaN and u < 0 give 0).  Over the first 2^k points of a Sobol
 * coordinate and n a power of two <= 2^k, each index is hit exactly
 * 2^k / n times. */
size_t sp__choose_index(double u, size_t n);

/* Weighted choice: the first i with u < cdf[i] (binary search), for a
 * non-decreasing cdf whose last entry is 1.  u is clamped into
 * [0, 1 - 2^-53] first; n - 1 when no entry exceeds u.  n > 0. */
size_t sp__choose_weighted(double u, const double *cdf, size_t n);

/* Deep copy (values, weights, cdf).  dst is overwritten, not freed first. */
sp_status sp__dist_copy(sp__dist *dst, const sp__dist *src);

/* Free the owned arrays and set them to NULL (n = 0).  NULL d is allowed. */
void sp__dist_free(sp__dist *d);

/* The standard normal quantile PhiInv(p): Acklam's rational approximation
 * (relative error 1.15e-9) refined by one Halley step on
 * Phi(x) = erfc(-x / sqrt 2) / 2, which brings it to about 1e-15 (a few ulp).
 * Computed for p <= 0.5 and mirrored, PhiInv(1 - p) = -PhiInv(p) (1 - p is
 * exact for p >= 0.5), so it is exactly antisymmetric and PhiInv(0.5) = 0.
 * p is clamped into [1e-300, 1 - 2^-53] (PhiInv(1e-300) = -37.04, and
 * p = 1 - 2^-53 gives 8.21); NaN gives NaN. */
double sp__inverse_normal_cdf(double p);

/* The smallest interval [*lo, *hi] holding every value a prepared
 * distribution can give (infinite bounds for an unknown kind). */
void sp__dist_support(const sp__dist *d, double *lo, double *hi);

#endif
