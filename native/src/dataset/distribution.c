/*
 * distribution.c - see distribution.h.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/distribution.h"

/* The largest double below 1 (1 - 2^-53). */
#define SP__BELOW_ONE 0.99999999999999988897769753748434595763683319091796875

static double clamp_unit(double u)
{
    if (!(u >= 0.0)) /* also NaN */
        return 0.0;
    if (u > SP__BELOW_ONE)
        return SP__BELOW_ONE;
    return u;
}

static double clamp(double x, double lo, double hi)
{
    if (x < lo)
        return lo;
    if (x > hi)
        return hi;
    return x;
}

/* --- the normal quantile --------------------------------------------------- */

/* Acklam's coefficients (P. J. Acklam, "An algorithm for computing the
 * inverse normal cumulative distribution function", 2003). */
static const double acklam_a[6] = {
    -3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
    1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
static const double acklam_b[5] = {
    -5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
    6.680131188771972e+01, -1.328068155288572e+01};
static const double acklam_c[6] = {
    -7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
    -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00};
static const double acklam_d[4] = {
    7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
    3.754408661907416e+00};

/* PhiInv(p) for 0 < p <= 0.5. */
static double inverse_normal_lower(double p)
{
    const double p_low = 0.02425;
    double x;
    if (p < p_low) {
        double q = sqrt(-2.0 * log(p));
        x = (((((acklam_c[0] * q + acklam_c[1]) * q + acklam_c[2]) * q +
               acklam_c[3]) * q + acklam_c[4]) * q + acklam_c[5]) /
            ((((acklam_d[0] * q + acklam_d[1]) * q + acklam_d[2]) * q +
              acklam_d[3]) * q + 1.0);
    } else {
        double q = p - 0.5;
        double r = q * q;
        x = (((((acklam_a[0] * r + acklam_a[1]) * r + acklam_a[2]) * r +
               acklam_a[3]) * r + acklam_a[4]) * r + acklam_a[5]) * q /
            (((((acklam_b[0] * r + acklam_b[1]) * r + acklam_b[2]) * r +
               acklam_b[3]) * r + acklam_b[4]) * r + 1.0);
    }
    /* One Halley step on f(x) = Phi(x) - p:  e = f(x), u = e / phi(x),
     * x -= u / (1 + x u / 2).  f is evaluated so that it keeps its relative
     * accuracy: in the tail as erfc(-x/sqrt 2)/2 - p, near the centre as
     * erf(x/sqrt 2)/2 - (p - 0.5), p - 0.5 being exact for p >= 0.25
     * (Sterbenz), so that PhiInv stays accurate relative to a small x. */
    double e;
    if (p >= 0.25)
        e = 0.5 * erf(x * 0.70710678118654752440) - (p - 0.5);
    else
        e = 0.5 * erfc(-x * 0.70710678118654752440) - p;
    double u = e * 2.50662827463100050242 * exp(0.5 * x * x);
    return x - u / (1.0 + 0.5 * x * u);
}

double sp__inverse_normal_cdf(double p)
{
    if (isnan(p))
        return p;
    if (p < 1e-300)
        p = 1e-300;
    if (p > SP__BELOW_ONE)
        p = SP__BELOW_ONE;
    if (p > 0.5)
        return -inverse_normal_lower(1.0 - p); /* 1 - p exact (Sterbenz) */
    return inverse_normal_lower(p);
}

/* --- discrete choices ------------------------------------------------------ */

size_t sp__choose_index(double u, size_t n)
{
    if (n == 0)
        return 0;
    u = clamp_unit(u);
    double x = floor(u * (double)n);
    if (x >= (double)n) /* rounding of u * n for huge n */
        return n - 1;
    size_t i = (size_t)x;
    return i < n ? i : n - 1;
}

size_t sp__choose_weighted(double u, const double *cdf, size_t n)
{
    if (n == 0 || !cdf)
        return 0;
    u = clamp_unit(u);
    /* first i in [lo, hi) with u < cdf[i]; invariant: all before lo are <= u */
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (u < cdf[mid])
            hi = mid;
        else
            lo = mid + 1;
    }
    return lo < n ? lo : n - 1;
}

/* --- preparing, mapping ---------------------------------------------------- */

static int fail(const char **why, const char *reason)
{
    if (why)
        *why = reason;
    return -1;
}

static int all_finite(const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

int sp__dist_prepare(sp__dist *d, const char **why)
{
    if (!d)
        return fail(why, "no distribution");
    switch (d->kind) {
    case SP__DIST_UNIFORM:
        if (!isfinite(d->min) || !isfinite(d->max))
            return fail(why, "min and max must be finite");
        if (d->min > d->max)
            return fail(why, "min must not exceed max");
        if (!isfinite(d->max - d->min))
            return fail(why, "the range max - min is too large");
        return 0;
    case SP__DIST_LOGUNIFORM:
        if (!isfinite(d->min) || !isfinite(d->max))
            return fail(why, "min and max must be finite");
        if (!(d->min > 0.0))
            return fail(why, "a log-uniform min must be positive");
        if (d->min > d->max)
            return fail(why, "min must not exceed max");
        return 0;
    case SP__DIST_NORMAL:
        if (!isfinite(d->mean))
            return fail(why, "mean must be finite");
        if (!isfinite(d->stddev))
            return fail(why, "stddev must be finite");
        if (d->stddev < 0.0)
            return fail(why, "stddev must not be negative");
        if (isnan(d->min) || isnan(d->max))
            return fail(why, "min and max must be numbers");
        if (d->min > d->max)
            return fail(why, "min must not exceed max");
        return 0;
    case SP__DIST_CHOICE:
        if (d->n == 0 || !d->values)
            return fail(why, "a choice needs at least one value");
        if (!all_finite(d->values, d->n))
            return fail(why, "values must be finite");
        return 0;
    case SP__DIST_TABULAR: {
        if (d->n == 0 || !d->values)
            return fail(why, "a table needs at least one value");
        if (!all_finite(d->values, d->n))
            return fail(why, "values must be finite");
        if (!d->weights)
            return fail(why, "a table needs one weight per value");
        double sum = 0.0;
        size_t last = 0; /* the last index with a positive weight */
        for (size_t i = 0; i < d->n; i++) {
            double w = d->weights[i];
            if (!isfinite(w))
                return fail(why, "weights must be finite");
            if (w < 0.0)
                return fail(why, "weights must not be negative");
            if (w > 0.0)
                last = i;
            sum += w;
        }
        if (!(sum > 0.0))
            return fail(why, "weights must not all be zero");
        if (!isfinite(sum))
            return fail(why, "the sum of the weights is too large");
        double *cdf = malloc(d->n * sizeof *cdf);
        if (!cdf)
            return fail(why, "out of memory");
        double acc = 0.0;
        for (size_t i = 0; i < d->n; i++) {
            acc += d->weights[i];
            /* from the last positive weight on, exactly 1: trailing zero
             * weights are never chosen, and u < 1 always finds an entry */
            cdf[i] = i >= last ? 1.0 : acc / sum;
            if (cdf[i] > 1.0)
                cdf[i] = 1.0;
        }
        free(d->cdf);
        d->cdf = cdf;
        return 0;
    }
    case SP__DIST_FIXED:
        if (!isfinite(d->value))
            return fail(why, "value must be finite");
        return 0;
    }
    return fail(why, "unknown distribution kind");
}

size_t sp__dist_index(const sp__dist *d, double u)
{
    if (!d || d->n == 0)
        return 0;
    if (d->kind == SP__DIST_CHOICE)
        return sp__choose_index(u, d->n);
    if (d->kind == SP__DIST_TABULAR)
        return sp__choose_weighted(u, d->cdf, d->n);
    return 0;
}

double sp__dist_map(const sp__dist *d, double u)
{
    if (!d)
        return NAN;
    u = clamp_unit(u);
    switch (d->kind) {
    case SP__DIST_UNIFORM:
        return clamp(d->min + u * (d->max - d->min), d->min, d->max);
    case SP__DIST_LOGUNIFORM: {
        double lo = log(d->min), hi = log(d->max);
        return clamp(exp(lo + u * (hi - lo)), d->min, d->max);
    }
    case SP__DIST_NORMAL: {
        const double eps = 1.16415321826934814453125e-10; /* 2^-33 */
        double p = clamp(u, eps, 1.0 - eps);
        double x = d->mean + d->stddev * sp__inverse_normal_cdf(p);
        return clamp(x, d->min, d->max);
    }
    case SP__DIST_CHOICE:
        if (d->n == 0 || !d->values)
            return NAN;
        return d->values[sp__choose_index(u, d->n)];
    case SP__DIST_TABULAR:
        if (d->n == 0 || !d->values || !d->cdf)
            return NAN;
        return d->values[sp__choose_weighted(u, d->cdf, d->n)];
    case SP__DIST_FIXED:
        return d->value;
    }
    return NAN;
}

/* --- copy, free ------------------------------------------------------------ */

static sp_status dup_array(double **dst, const double *src, size_t n)
{
    *dst = NULL;
    if (!src || n == 0)
        return SP_OK;
    *dst = malloc(n * sizeof **dst);
    if (!*dst)
        return SP_ERROR_OUT_OF_MEMORY;
    memcpy(*dst, src, n * sizeof **dst);
    return SP_OK;
}

sp_status sp__dist_copy(sp__dist *dst, const sp__dist *src)
{
    if (!dst || !src)
        return SP_ERROR_INVALID_ARGUMENT;
    sp__dist tmp = *src;
    tmp.values = tmp.weights = tmp.cdf = NULL;
    if (dup_array(&tmp.values, src->values, src->n) != SP_OK ||
        dup_array(&tmp.weights, src->weights, src->n) != SP_OK ||
        dup_array(&tmp.cdf, src->cdf, src->n) != SP_OK) {
        sp__dist_free(&tmp);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    *dst = tmp;
    return SP_OK;
}

void sp__dist_free(sp__dist *d)
{
    if (!d)
        return;
    free(d->values);
    free(d->weights);
    free(d->cdf);
    d->values = d->weights = d->cdf = NULL;
    d->n = 0;
}

/* The smallest interval holding every value a prepared distribution can
 * give. */
void sp__dist_support(const sp__dist *d, double *lo, double *hi)
{
    switch (d->kind) {
    case SP__DIST_UNIFORM:
    case SP__DIST_LOGUNIFORM:
    case SP__DIST_NORMAL:
        *lo = d->min;
        *hi = d->max;
        return;
    case SP__DIST_FIXED:
        *lo = *hi = d->value;
        return;
    case SP__DIST_CHOICE:
    case SP__DIST_TABULAR:
        *lo = INFINITY;
        *hi = -INFINITY;
        for (size_t i = 0; i < d->n; i++) {
            if (d->kind == SP__DIST_TABULAR && d->weights && !(d->weights[i] > 0))
                continue;
            if (d->values[i] < *lo)
                *lo = d->values[i];
            if (d->values[i] > *hi)
                *hi = d->values[i];
        }
        return;
    }
    *lo = -INFINITY;
    *hi = INFINITY;
}
