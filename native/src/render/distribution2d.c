/*
 * distribution2d.c - piecewise-constant 1D/2D distributions; see
 * distribution2d.h.
 */
#include "render/distribution2d.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define SP__ONE_MINUS_EPS 0x1.fffffep-1f /* the largest float below 1 */
#define SP__DIST_MAX_BINS ((size_t)1 << 28)
#define SP__DIST_MAX_SIDE (1 << 24)

static float clamp_unit(float u)
{
    if (!(u > 0.0f)) /* also NaN */
        return 0.0f;
    return u < SP__ONE_MINUS_EPS ? u : SP__ONE_MINUS_EPS;
}

static double weight(float f)
{
    return (isfinite(f) && f > 0.0f) ? (double)f : 0.0;
}

/* Fill cdf[0..n] from f[0..n-1]; returns the sum of the sanitised weights. */
static double build_cdf(float *cdf, const float *f, int n)
{
    double sum = 0.0;
    for (int i = 0; i < n; i++)
        sum += weight(f[i]);
    cdf[0] = 0.0f;
    if (sum > 0.0) {
        double acc = 0.0;
        for (int i = 1; i < n; i++) {
            acc += weight(f[i - 1]);
            cdf[i] = (float)(acc / sum);
        }
    } else {
        for (int i = 1; i < n; i++)
            cdf[i] = (float)((double)i / (double)n);
    }
    cdf[n] = 1.0f;
    return sum;
}

/* The bin of x for n bins, the one formula used by every lookup. */
static int bin_of(float x, int n)
{
    if (!(x > 0.0f))
        return 0;
    float t = x * (float)n;
    if (!(t < (float)n))
        return n - 1;
    int i = (int)t;
    return i < n - 1 ? i : n - 1;
}

/* The largest i in [lo, hi] with cdf[i] <= u, given cdf[lo] <= u. */
static int search(const float *cdf, int lo, int hi, float u)
{
    while (lo < hi) {
        int mid = lo + (hi - lo + 1) / 2;
        if (cdf[mid] <= u)
            lo = mid;
        else
            hi = mid - 1;
    }
    return lo;
}

/* The largest i in [0, n-1] with cdf[i] <= u (u in [0,1)): cdf[i+1] > u. */
static int find_bin(const float *cdf, int n, float u)
{
    return search(cdf, 0, n - 1, u);
}

/* The guide table of a cdf (n + 1 entries): guide[k] = find_bin(k / n) for
 * k < n, guide[n] = n - 1.  The bin of u lies in [guide[k], guide[k + 1]]
 * for k = floor(u n). */
static void build_guide(int *guide, const float *cdf, int n)
{
    for (int k = 0; k < n; k++)
        guide[k] = find_bin(cdf, n, (float)((double)k / (double)n));
    guide[n] = n - 1;
}

/* find_bin(cdf, n, u) through the guide table: the same bin (the two steps
 * at the end absorb the rounding of k, so the result is exact), in a
 * search over the few bins between two guide entries. */
static int find_bin_guided(const float *cdf, const int *guide, int n, float u)
{
    int k = bin_of(u, n);
    int i = search(cdf, guide[k], guide[k + 1], u);
    while (i > 0 && cdf[i] > u)
        i--;
    while (i < n - 1 && cdf[i + 1] <= u)
        i++;
    return i;
}

/* Continuous sample in bin i of a cdf; the result is in bin i by bin_of. */
static float sample_in(const float *cdf, const int *guide, int n, float u, int *bin_out)
{
    u = clamp_unit(u);
    int i = find_bin_guided(cdf, guide, n, u);
    float w = cdf[i + 1] - cdf[i];
    double du = w > 0.0f ? ((double)u - (double)cdf[i]) / (double)w : 0.5;
    if (du < 0.0)
        du = 0.0;
    if (du > 1.0)
        du = 1.0;
    float x = (float)(((double)i + du) / (double)n);
    if (x > SP__ONE_MINUS_EPS)
        x = SP__ONE_MINUS_EPS;
    /* rounding can land on a neighbouring bin's edge: step back inside */
    while (bin_of(x, n) > i)
        x = nextafterf(x, 0.0f);
    while (bin_of(x, n) < i)
        x = nextafterf(x, 1.0f);
    *bin_out = i;
    return x;
}

static float cdf_prob(const float *cdf, int n, int i)
{
    if (i < 0 || i >= n)
        return 0.0f;
    return cdf[i + 1] - cdf[i];
}

/* ---- 1D ----------------------------------------------------------------- */

sp_status sp__distribution1d_init(sp__distribution1d *d, const float *f, int n)
{
    if (!d)
        return SP_ERROR_INVALID_ARGUMENT;
    memset(d, 0, sizeof *d);
    if (!f || n < 1)
        return SP_ERROR_INVALID_ARGUMENT;
    if ((size_t)n > SP__DIST_MAX_BINS)
        return SP_ERROR_OUT_OF_RANGE;
    float *cdf = malloc(((size_t)n + 1) * sizeof *cdf);
    int *guide = malloc(((size_t)n + 1) * sizeof *guide);
    if (!cdf || !guide) {
        free(cdf);
        free(guide);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    d->sum = build_cdf(cdf, f, n);
    build_guide(guide, cdf, n);
    d->cdf = cdf;
    d->guide = guide;
    d->n = n;
    return SP_OK;
}

void sp__distribution1d_free(sp__distribution1d *d)
{
    if (!d)
        return;
    free(d->cdf);
    free(d->guide);
    memset(d, 0, sizeof *d);
}

float sp__distribution1d_bin_probability(const sp__distribution1d *d, int i)
{
    return cdf_prob(d->cdf, d->n, i);
}

int sp__distribution1d_sample_discrete(const sp__distribution1d *d, float u, float *prob)
{
    int i = find_bin_guided(d->cdf, d->guide, d->n, clamp_unit(u));
    if (prob)
        *prob = cdf_prob(d->cdf, d->n, i);
    return i;
}

float sp__distribution1d_sample(const sp__distribution1d *d, float u, float *pdf, int *bin)
{
    int i;
    float x = sample_in(d->cdf, d->guide, d->n, u, &i);
    if (pdf)
        *pdf = cdf_prob(d->cdf, d->n, i) * (float)d->n;
    if (bin)
        *bin = i;
    return x;
}

float sp__distribution1d_pdf(const sp__distribution1d *d, float x)
{
    return cdf_prob(d->cdf, d->n, bin_of(x, d->n)) * (float)d->n;
}

/* ---- 2D ----------------------------------------------------------------- */

sp_status sp__distribution2d_init(sp__distribution2d *d, const float *f, int nu, int nv)
{
    if (!d)
        return SP_ERROR_INVALID_ARGUMENT;
    memset(d, 0, sizeof *d);
    if (!f || nu < 1 || nv < 1)
        return SP_ERROR_INVALID_ARGUMENT;
    if (nu >= SP__DIST_MAX_SIDE || nv >= SP__DIST_MAX_SIDE ||
        (size_t)nu * (size_t)nv > SP__DIST_MAX_BINS)
        return SP_ERROR_OUT_OF_RANGE;
    size_t stride = (size_t)nu + 1;
    float *cond = malloc((size_t)nv * stride * sizeof *cond);
    float *marg = malloc(((size_t)nv + 1) * sizeof *marg);
    int *cond_guide = malloc((size_t)nv * stride * sizeof *cond_guide);
    int *marg_guide = malloc(((size_t)nv + 1) * sizeof *marg_guide);
    double *rs = malloc((size_t)nv * sizeof *rs);
    if (!cond || !marg || !cond_guide || !marg_guide || !rs) {
        free(cond);
        free(marg);
        free(cond_guide);
        free(marg_guide);
        free(rs);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    /* the conditionals, and the row sums (double) for the marginal */
    double total = 0.0;
    for (int j = 0; j < nv; j++) {
        rs[j] = build_cdf(cond + (size_t)j * stride, f + (size_t)j * (size_t)nu, nu);
        build_guide(cond_guide + (size_t)j * stride, cond + (size_t)j * stride, nu);
        total += rs[j];
    }
    marg[0] = 0.0f;
    if (total > 0.0) {
        double acc = 0.0;
        for (int j = 1; j < nv; j++) {
            acc += rs[j - 1];
            marg[j] = (float)(acc / total);
        }
    } else {
        for (int j = 1; j < nv; j++)
            marg[j] = (float)((double)j / (double)nv);
    }
    marg[nv] = 1.0f;
    build_guide(marg_guide, marg, nv);
    free(rs);
    d->nu = nu;
    d->nv = nv;
    d->conditional = cond;
    d->marginal = marg;
    d->conditional_guide = cond_guide;
    d->marginal_guide = marg_guide;
    d->sum = total;
    return SP_OK;
}

void sp__distribution2d_free(sp__distribution2d *d)
{
    if (!d)
        return;
    free(d->conditional);
    free(d->marginal);
    free(d->conditional_guide);
    free(d->marginal_guide);
    memset(d, 0, sizeof *d);
}

float sp__distribution2d_bin_probability(const sp__distribution2d *d, int i, int j)
{
    if (i < 0 || i >= d->nu || j < 0 || j >= d->nv)
        return 0.0f;
    return cdf_prob(d->marginal, d->nv, j) *
           cdf_prob(d->conditional + (size_t)j * ((size_t)d->nu + 1), d->nu, i);
}

float sp__distribution2d_bin_pdf(const sp__distribution2d *d, int i, int j)
{
    if (i < 0 || i >= d->nu || j < 0 || j >= d->nv)
        return 0.0f;
    float pm = cdf_prob(d->marginal, d->nv, j) * (float)d->nv;
    float pc = cdf_prob(d->conditional + (size_t)j * ((size_t)d->nu + 1), d->nu, i) * (float)d->nu;
    return pm * pc;
}

void sp__distribution2d_sample(const sp__distribution2d *d, float u1, float u2, float xy[2],
                               float *pdf, int *col, int *row)
{
    int j, i;
    size_t stride = (size_t)d->nu + 1;
    float y = sample_in(d->marginal, d->marginal_guide, d->nv, u1, &j);
    float x = sample_in(d->conditional + (size_t)j * stride, d->conditional_guide + (size_t)j * stride,
                        d->nu, u2, &i);
    xy[0] = x;
    xy[1] = y;
    if (pdf)
        *pdf = sp__distribution2d_bin_pdf(d, i, j);
    if (col)
        *col = i;
    if (row)
        *row = j;
}

float sp__distribution2d_pdf(const sp__distribution2d *d, const float xy[2])
{
    return sp__distribution2d_bin_pdf(d, bin_of(xy[0], d->nu), bin_of(xy[1], d->nv));
}

size_t sp__distribution2d_bytes(const sp__distribution2d *d)
{
    if (!d->conditional)
        return 0;
    size_t values = (size_t)d->nv * ((size_t)d->nu + 1) + (size_t)d->nv + 1;
    return values * (sizeof(float) + sizeof(int)); /* the cdfs and their guide tables */
}
