/*
 * fit.c - estimating the stage's sensor parameters from photos
 * (synthpipe/post_fit.h, `synthpipe post-fit`, docs/post.md "Matching a real
 * dataset"): the signal-dependent noise, the blur at edges, the JPEG quality.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "io/image_io.h"
#include "synthpipe/post_fit.h"

#define BLOCK 8                 /* noise blocks: BLOCK x BLOCK pixels */
#define LEVELS 24               /* intensity levels (uniform in display value) */
#define LEVEL_MIN_BLOCKS 8      /* blocks a level needs to count */
#define NOISE_PERCENTILE 0.25   /* of the block variances of a level */
#define EDGE_ALONG 8            /* edge window: +-8 rows (or columns) along the edge */
#define EDGE_ACROSS 14          /* +-14 pixels across it */
#define EDGE_MIN_SLANT 0.035    /* tan 2 degrees: the edge must cross pixel phases */
#define EDGE_MAX 32             /* edges measured per photo */
#define EDGE_TRIES 256          /* windows tried per photo */
#define FULL_WELL 10000.0       /* the stage's default (dataset/post_types.c) */

typedef struct fit_block {
    float mean;                 /* linear */
    float var;                  /* residual variance, linear^2 */
    float var_q;                /* the 8-bit quantisation's share of it */
} fit_block;

struct sp_post_fit {
    size_t images;
    fit_block *blocks;
    size_t block_count, block_cap;
    double *sigmas;
    size_t sigma_count, sigma_cap;
    double *qualities;
    size_t quality_count, quality_cap, quality_exact;
    /* the levels of the last sp_post_fit_get / _xml */
    double level_mean[LEVELS], level_var[LEVELS];
    size_t level_blocks[LEVELS], level_count;
    char *xml;
};

sp_status sp_post_fit_new(sp_post_fit **out)
{
    if (!out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = calloc(1, sizeof **out);
    return *out ? SP_OK : SP_ERROR_OUT_OF_MEMORY;
}

void sp_post_fit_free(sp_post_fit *fit)
{
    if (!fit)
        return;
    free(fit->blocks);
    free(fit->sigmas);
    free(fit->qualities);
    free(fit->xml);
    free(fit);
}

/* --- JPEG quantisation tables ---------------------------------------------- */

/* ITU-T T.81 Annex K, natural (row-major) order. */
static const unsigned char std_luma[64] = {
    16, 11, 10, 16, 24,  40,  51,  61,  12, 12, 14, 19, 26,  58,  60,  55,
    14, 13, 16, 24, 40,  57,  69,  56,  14, 17, 22, 29, 51,  87,  80,  62,
    18, 22, 37, 56, 68,  109, 103, 77,  24, 35, 55, 64, 81,  104, 113, 92,
    49, 64, 78, 87, 103, 121, 120, 101, 72, 92, 95, 98, 112, 100, 103, 99};
static const unsigned char std_chroma[64] = {
    17, 18, 24, 47, 99, 99, 99, 99, 18, 21, 26, 66, 99, 99, 99, 99,
    24, 26, 56, 99, 99, 99, 99, 99, 47, 66, 99, 99, 99, 99, 99, 99,
    99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99,
    99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99, 99};
/* natural position of the k-th coefficient in zigzag order (DQT order) */
static const unsigned char zigzag[64] = {
    0,  1,  8,  16, 9,  2,  3,  10, 17, 24, 32, 25, 18, 11, 4,  5,
    12, 19, 26, 33, 40, 48, 41, 34, 27, 20, 13, 6,  7,  14, 21, 28,
    35, 42, 49, 56, 57, 50, 43, 36, 29, 22, 15, 23, 30, 37, 44, 51,
    58, 59, 52, 45, 38, 31, 39, 46, 53, 60, 61, 54, 47, 55, 62, 63};

/* libjpeg's jpeg_set_quality (force_baseline): the table at quality q. */
static int scaled(int base, int q)
{
    int scale = q < 50 ? 5000 / q : 200 - 2 * q;
    long v = ((long)base * scale + 50) / 100;
    return v < 1 ? 1 : v > 255 ? 255 : (int)v;
}

/* The quantisation tables 0 and 1 of a JPEG file (natural order); returns
 * the number found (0: not a JPEG or no table). */
static int jpeg_tables(const unsigned char *d, size_t n, int t[2][64], int have[2])
{
    have[0] = have[1] = 0;
    if (n < 4 || d[0] != 0xFF || d[1] != 0xD8)
        return 0;
    size_t i = 2;
    while (i + 4 <= n) {
        if (d[i] != 0xFF) {
            i++;
            continue;
        }
        unsigned m = d[i + 1];
        if (m == 0xFF) {
            i++;
            continue;
        }
        if (m == 0xD8 || (m >= 0xD0 && m <= 0xD7) || m == 0x01) {
            i += 2;
            continue;
        }
        if (m == 0xDA || m == 0xD9)
            break; /* start of scan: every table is before it */
        size_t len = ((size_t)d[i + 2] << 8) | d[i + 3];
        if (len < 2 || i + 2 + len > n)
            break;
        if (m == 0xDB) {
            size_t p = i + 4, end = i + 2 + len;
            while (p < end) {
                int pq = d[p] >> 4, tq = d[p] & 15;
                size_t sz = pq ? 128 : 64;
                if (p + 1 + sz > end)
                    break;
                if (tq < 2) {
                    for (int k = 0; k < 64; k++)
                        t[tq][zigzag[k]] =
                            pq ? (d[p + 1 + 2 * k] << 8) | d[p + 2 + 2 * k] : d[p + 1 + k];
                    have[tq] = 1;
                }
                p += 1 + sz;
            }
        }
        i += 2 + len;
    }
    return have[0] + have[1];
}

/* The quality 1..100 whose libjpeg tables are closest (sum of squared log
 * ratios) to the file's; *exact when they are equal. */
static int jpeg_quality(const int t[2][64], const int have[2], int *exact)
{
    int best = 0;
    double best_err = INFINITY;
    *exact = 0;
    for (int q = 1; q <= 100; q++) {
        double err = 0;
        int same = 1;
        for (int c = 0; c < 2; c++) {
            if (!have[c])
                continue;
            const unsigned char *base = c ? std_chroma : std_luma;
            for (int k = 0; k < 64; k++) {
                int s = scaled(base[k], q);
                double r = log((double)(t[c][k] ? t[c][k] : 1) / s);
                err += r * r;
                same &= s == t[c][k];
            }
        }
        if (err < best_err) {
            best_err = err;
            best = q;
            *exact = same;
        }
    }
    return best;
}

/* --- growing arrays ---------------------------------------------------------- */

static int push_block(sp_post_fit *f, fit_block b)
{
    if (sp__grow((void **)&f->blocks, &f->block_cap, f->block_count + 1, sizeof b) != SP_OK)
        return -1;
    f->blocks[f->block_count++] = b;
    return 0;
}

static int push_double(double **a, size_t *count, size_t *cap, double v)
{
    if (sp__grow((void **)a, cap, *count + 1, sizeof v) != SP_OK)
        return -1;
    (*a)[(*count)++] = v;
    return 0;
}

/* --- noise ------------------------------------------------------------------- */

/* d linear / d display of the sRGB decoding at display value v. */
static double srgb_slope(double v)
{
    if (v <= 0.04045)
        return 1.0 / 12.92;
    return 2.4 / 1.055 * pow((v + 0.055) / 1.055, 1.4);
}

static double srgb_decode(double v)
{
    return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
}

/* The flat blocks of one channel (display values v, channel c of ch). */
static int noise_blocks(sp_post_fit *f, const float *v, int w, int h, int ch, int c, int bits8)
{
    const double half = (BLOCK - 1) / 2.0;
    double sxx = 0;
    for (int i = 0; i < BLOCK; i++)
        sxx += (i - half) * (i - half);
    sxx *= BLOCK; /* sum over the block of x^2 (and of y^2) */
    for (int by = 0; by + BLOCK <= h; by += BLOCK)
        for (int bx = 0; bx + BLOCK <= w; bx += BLOCK) {
            double l[BLOCK * BLOCK], sum = 0, sx = 0, sy = 0, q = 0;
            int clipped = 0;
            for (int y = 0; y < BLOCK; y++)
                for (int x = 0; x < BLOCK; x++) {
                    double d = v[((size_t)(by + y) * w + bx + x) * ch + c];
                    clipped |= d <= 0.0 || d >= 1.0;
                    double lin = srgb_decode(d);
                    double s = srgb_slope(d);
                    q += s * s;
                    l[y * BLOCK + x] = lin;
                    sum += lin;
                    sx += lin * (x - half);
                    sy += lin * (y - half);
                }
            if (clipped)
                continue; /* a clipped value's noise is not the sensor's */
            double a = sum / (BLOCK * BLOCK), gx = sx / sxx, gy = sy / sxx, rr = 0;
            for (int y = 0; y < BLOCK; y++)
                for (int x = 0; x < BLOCK; x++) {
                    double r = l[y * BLOCK + x] - (a + gx * (x - half) + gy * (y - half));
                    rr += r * r;
                }
            fit_block b;
            b.mean = (float)a;
            b.var = (float)(rr / (BLOCK * BLOCK - 3));
            /* uniform quantisation to 1/255: variance (1/255)^2 / 12 in display values */
            b.var_q = bits8 ? (float)(q / (BLOCK * BLOCK) / (12.0 * 255.0 * 255.0)) : 0.0f;
            if (push_block(f, b) != 0)
                return -1;
        }
    return 0;
}

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The p-quantile over the mean of a chi-square variable with k degrees of
 * freedom (Wilson-Hilferty), z the standard normal quantile of p. */
static double chi2_quantile_ratio(double k, double z)
{
    double a = 2.0 / (9.0 * k);
    double r = 1.0 - a + z * sqrt(a);
    return r * r * r;
}

/* Per level: the NOISE_PERCENTILE of its blocks' variances (the flattest,
 * scaled back to a mean), less the quantisation's. */
static int levels(sp_post_fit *f)
{
    f->level_count = 0;
    float *vars = malloc((f->block_count ? f->block_count : 1) * sizeof *vars);
    if (!vars)
        return -1;
    /* z of the 25th percentile */
    const double ratio = chi2_quantile_ratio(BLOCK * BLOCK - 3, -0.6744897501960817);
    for (int lv = 0; lv < LEVELS; lv++) {
        double lo = srgb_decode((double)lv / LEVELS), hi = srgb_decode((double)(lv + 1) / LEVELS);
        size_t n = 0;
        double msum = 0, qsum = 0;
        for (size_t i = 0; i < f->block_count; i++) {
            const fit_block *b = &f->blocks[i];
            if (b->mean < lo || b->mean >= hi)
                continue;
            vars[n++] = b->var;
            msum += b->mean;
            qsum += b->var_q;
        }
        if (n < LEVEL_MIN_BLOCKS)
            continue;
        qsort(vars, n, sizeof *vars, cmp_float);
        double p = vars[(size_t)(NOISE_PERCENTILE * (double)(n - 1) + 0.5)] / ratio;
        double mean = msum / (double)n, var = p - qsum / (double)n;
        /* near 0 or 1 some pixels clip, and their blocks are left out: the
         * rest is biased towards less noise */
        double sd = sqrt(var > 0 ? var : 0);
        if (mean - 3 * sd <= 0 || mean + 3 * sd >= 1)
            continue;
        size_t k = f->level_count++;
        f->level_mean[k] = mean;
        f->level_var[k] = var;
        f->level_blocks[k] = n;
    }
    free(vars);
    return 0;
}

/* var = a x + b by weighted least squares (weights: blocks / model var^2),
 * two rounds. */
static int noise_model(const sp_post_fit *f, double *a, double *b)
{
    if (f->level_count < 2)
        return 0;
    double ca = 0, cb = 0;
    for (int round = 0; round < 3; round++) {
        double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
        for (size_t i = 0; i < f->level_count; i++) {
            double x = f->level_mean[i], y = f->level_var[i];
            double m = round ? ca * x + cb : y;
            if (!(m > 0))
                m = fabs(y) > 0 ? fabs(y) : 1e-12;
            double w = (double)f->level_blocks[i] / (m * m);
            sw += w;
            sx += w * x;
            sy += w * y;
            sxx += w * x * x;
            sxy += w * x * y;
        }
        double det = sw * sxx - sx * sx;
        if (!(det > 0))
            return 0;
        ca = (sw * sxy - sx * sy) / det;
        cb = (sy - ca * sx) / sw;
        if (cb < 0) { /* no read noise measurable: a line through 0 */
            cb = 0;
            ca = sxy / sxx;
        }
    }
    if (!(ca > 0))
        return 0;
    *a = ca;
    *b = cb;
    return 1;
}

/* --- blur ------------------------------------------------------------------- */

/* The edge spread of a step through a Gaussian of sigma s and a pixel's box
 * (width 1): the mean of Phi((d - u) / s) over u in [-1/2, 1/2]. */
static double esf_box(double d, double s)
{
    /* G(x) = x Phi(x/s) + s phi(x/s) is the integral of Phi(x/s) */
    double xa = d + 0.5, xb = d - 0.5;
    double pa = 0.5 * erfc(-xa / (s * sqrt(2.0))), pb = 0.5 * erfc(-xb / (s * sqrt(2.0)));
    double fa = exp(-0.5 * xa * xa / (s * s)), fb = exp(-0.5 * xb * xb / (s * s));
    const double inv_sqrt_2pi = 0.3989422804014327;
    return xa * pa + s * inv_sqrt_2pi * fa - (xb * pb + s * inv_sqrt_2pi * fb);
}

/* Least-squares fit of lo + (hi - lo) esf_box(d - t, s) to n points: for
 * given (t, s) lo and hi are linear.  Returns the residual sum of squares;
 * e: scratch of n values. */
static double esf_fit(const double *d, const double *v, int n, double t, double s, double *lo,
                      double *hi, double *e)
{
    double s00 = 0, s01 = 0, s11 = 0, r0 = 0, r1 = 0, vv = 0;
    for (int i = 0; i < n; i++) {
        e[i] = esf_box(d[i] - t, s);
        double g = 1.0 - e[i];
        s00 += g * g;
        s01 += g * e[i];
        s11 += e[i] * e[i];
        r0 += g * v[i];
        r1 += e[i] * v[i];
        vv += v[i] * v[i];
    }
    double det = s00 * s11 - s01 * s01;
    if (!(det > 1e-12))
        return INFINITY;
    *lo = (r0 * s11 - r1 * s01) / det;
    *hi = (s00 * r1 - s01 * r0) / det;
    /* |v - G c|^2 = v.v - c.(G^T v) at the least-squares c */
    double rss = vv - (*lo * r0 + *hi * r1);
    return rss > 0 ? rss : 0;
}

/* A golden-section search of esf_fit's residual over one of (t, s) in
 * [ga, gb], the other fixed: over_t 1 searches t (s = other), 0 searches s
 * (t = other); lo and hi as esf_fit leaves them.  The midpoint of the
 * final bracket. */
static double golden(const double *d, const double *v, int n, int over_t, double other,
                     double ga, double gb, int steps, double *lo, double *hi, double *e)
{
    for (int k = 0; k < steps; k++) {
        double m1 = gb - 0.618034 * (gb - ga), m2 = ga + 0.618034 * (gb - ga);
        double f1 = over_t ? esf_fit(d, v, n, m1, other, lo, hi, e)
                           : esf_fit(d, v, n, other, m1, lo, hi, e);
        double f2 = over_t ? esf_fit(d, v, n, m2, other, lo, hi, e)
                           : esf_fit(d, v, n, other, m2, lo, hi, e);
        if (f1 < f2)
            gb = m2;
        else
            ga = m1;
    }
    return 0.5 * (ga + gb);
}

/* Measure the edge through pixel (x0, y0) of luminance L; `vertical`: the
 * edge runs along the columns (the gradient is horizontal).  The sigma of
 * the blur, or -1 when this is not a clean straight edge. */
static double edge_sigma(const float *L, int w, int h, int x0, int y0, int vertical)
{
    const int A = EDGE_ALONG, C = EDGE_ACROSS;
    /* coordinates along (a) and across (c) the edge */
    int a0 = vertical ? y0 : x0, c0 = vertical ? x0 : y0;
    int na = vertical ? h : w, nc = vertical ? w : h;
    if (a0 - A < 0 || a0 + A >= na || c0 - C < 0 || c0 + C >= nc)
        return -1;
#define AT(a, c) (vertical ? L[(size_t)(a) * w + (c)] : L[(size_t)(c) * w + (a)])
    /* the edge position on each line: the centroid of the derivative */
    double pos[2 * EDGE_ALONG + 1], sa = 0, sc = 0, saa = 0, sac = 0, spread = 0;
    double sign = AT(a0, c0 + 1) - AT(a0, c0 - 1) > 0 ? 1 : -1;
    for (int i = -A; i <= A; i++) {
        double num = 0, den = 0;
        for (int c = c0 - C; c < c0 + C; c++) {
            double dv = sign * (AT(a0 + i, c + 1) - AT(a0 + i, c));
            if (dv > 0) {
                num += dv * (c + 1.0); /* between pixel centres c + 0.5 and c + 1.5 */
                den += dv;
            }
        }
        if (!(den > 0))
            return -1;
        pos[i + A] = num / den;
        double m2 = 0;
        for (int c = c0 - C; c < c0 + C; c++) {
            double dv = sign * (AT(a0 + i, c + 1) - AT(a0 + i, c));
            if (dv > 0)
                m2 += dv * (c + 1.0 - pos[i + A]) * (c + 1.0 - pos[i + A]);
        }
        spread += m2 / den / (2 * A + 1);
        double a = a0 + i + 0.5;
        sa += a;
        sc += pos[i + A];
        saa += a * a;
        sac += a * pos[i + A];
    }
    double n = 2 * A + 1;
    double slope = (n * sac - sa * sc) / (n * saa - sa * sa);
    double icpt = (sc - slope * sa) / n;
    double rms = 0;
    for (int i = -A; i <= A; i++) {
        double r = pos[i + A] - (icpt + slope * (a0 + i + 0.5));
        rms += r * r;
    }
    rms = sqrt(rms / n);
    if (rms > 0.25 || fabs(slope) > 0.6)
        return -1; /* not a straight edge */
    /* slanted: a pixel-aligned step would not show the pixel's own box (a
     * discrete kernel on it is sharper than the model), and few phases */
    if (fabs(slope) < EDGE_MIN_SLANT)
        return -1;
    /* every pixel of the window at its signed distance from the line */
    double d[(2 * EDGE_ALONG + 1) * 2 * EDGE_ACROSS], v[(2 * EDGE_ALONG + 1) * 2 * EDGE_ACROSS];
    int m = 0;
    double norm = 1.0 / sqrt(1.0 + slope * slope);
    for (int i = -A; i <= A; i++)
        for (int c = c0 - C + 1; c <= c0 + C; c++) {
            double a = a0 + i + 0.5;
            d[m] = sign * ((c + 0.5) - (icpt + slope * a)) * norm;
            v[m] = AT(a0 + i, c);
            m++;
        }
#undef AT
    /* (t, s): from the lines' derivative spread (its variance is about
     * s^2 + 1/12), then golden-section refinements of each in turn */
    double e[(2 * EDGE_ALONG + 1) * 2 * EDGE_ACROSS], lo, hi;
    double bt = 0, bs = sqrt(spread > 0.1 ? spread - 1.0 / 12 : 0.02);
    for (int round = 0; round < 3; round++) {
        bs = golden(d, v, m, 0, bt, bs / (round ? 1.2 : 2.0), bs * (round ? 1.2 : 2.0), 24, &lo,
                    &hi, e);
        bt = golden(d, v, m, 1, bs, bt - (round ? 0.1 : 0.4), bt + (round ? 0.1 : 0.4), 20, &lo,
                    &hi, e);
    }
    double best = esf_fit(d, v, m, bt, bs, &lo, &hi, e);
    double contrast = hi - lo;
    /* a clean step: enough contrast, a small residual, wholly in the window */
    if (!(contrast > 0.02) || sqrt(best / m) > 0.08 * contrast || bs > C / 3.5)
        return -1;
    return bs;
}

typedef struct cand {
    float g;
    int x, y, vertical;
} cand;

static int cmp_cand(const void *a, const void *b)
{
    float x = ((const cand *)a)->g, y = ((const cand *)b)->g;
    return (x < y) - (x > y); /* strongest first */
}

static int blur_edges(sp_post_fit *f, const float *lin, int w, int h, int ch)
{
    size_t np = (size_t)w * h;
    float *L = malloc(np * sizeof *L);
    float *g = calloc(np, sizeof *g);
    cand *c = malloc(np * sizeof *c);
    int rc = -1;
    if (!L || !g || !c)
        goto done;
    for (size_t i = 0; i < np; i++) {
        const float *p = lin + i * ch;
        L[i] = ch >= 3 ? 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2] : p[0];
    }
    float gmax = 0;
    for (int y = 1; y + 1 < h; y++)
        for (int x = 1; x + 1 < w; x++) {
#define P(dx, dy) L[(size_t)(y + (dy)) * w + x + (dx)]
            float gx = (P(1, -1) + 2 * P(1, 0) + P(1, 1)) - (P(-1, -1) + 2 * P(-1, 0) + P(-1, 1));
            float gy = (P(-1, 1) + 2 * P(0, 1) + P(1, 1)) - (P(-1, -1) + 2 * P(0, -1) + P(1, -1));
#undef P
            g[(size_t)y * w + x] = sqrtf(gx * gx + gy * gy) * (fabsf(gx) >= fabsf(gy) ? 1 : -1);
            if (fabsf(g[(size_t)y * w + x]) > gmax)
                gmax = fabsf(g[(size_t)y * w + x]);
        }
    size_t nc = 0;
    for (int y = 1; y + 1 < h; y++)
        for (int x = 1; x + 1 < w; x++) {
            float v = g[(size_t)y * w + x], a = fabsf(v);
            if (a < 0.25f * gmax)
                continue;
            int vert = v > 0;
            /* a maximum across the edge */
            float n1 = fabsf(vert ? g[(size_t)y * w + x - 1] : g[(size_t)(y - 1) * w + x]);
            float n2 = fabsf(vert ? g[(size_t)y * w + x + 1] : g[(size_t)(y + 1) * w + x]);
            if (a < n1 || a < n2)
                continue;
            c[nc++] = (cand){a, x, y, vert};
        }
    qsort(c, nc, sizeof *c, cmp_cand);
    /* every window tried (an edge or not) keeps the others away from it */
    int tried[EDGE_TRIES][2], nt = 0, na = 0;
    for (size_t i = 0; i < nc && na < EDGE_MAX && nt < EDGE_TRIES; i++) {
        int near = 0;
        for (int k = 0; k < nt && !near; k++)
            near = abs(tried[k][0] - c[i].x) <= EDGE_ALONG && abs(tried[k][1] - c[i].y) <= EDGE_ALONG;
        if (near)
            continue;
        tried[nt][0] = c[i].x;
        tried[nt][1] = c[i].y;
        nt++;
        double s = edge_sigma(L, w, h, c[i].x, c[i].y, c[i].vertical);
        if (s < 0)
            continue;
        na++;
        if (push_double(&f->sigmas, &f->sigma_count, &f->sigma_cap, s) != 0)
            goto done;
    }
    rc = 0;
done:
    free(L);
    free(g);
    free(c);
    return rc;
}

/* --- adding a photo ------------------------------------------------------------ */

sp_status sp_post_fit_add(sp_post_fit *f, const char *path, sp_diagnostics *diag)
{
    if (!f || !path || !diag)
        return SP_ERROR_INVALID_ARGUMENT;
    sp__image img = {0};
    char *err = NULL;
    /* display values: normalised, not decoded (the noise needs them) */
    sp_status st = sp__image_read_channels(path, SP_COLORSPACE_LINEAR, 3, &img, &err);
    if (st != SP_OK) {
        size_t pl = strlen(path);
        sp__diag_addf(diag, path, 0, "%s",
                      err && !strncmp(err, path, pl) && err[pl] == ':' ? err + pl + 2
                      : err ? err : sp_status_string(st));
        free(err);
        return st == SP_ERROR_IO || st == SP_ERROR_OUT_OF_MEMORY ? st : SP_ERROR_INVALID_INPUT;
    }
    size_t np = (size_t)img.width * img.height, nv = np * 3;
    /* 8-bit: every value a multiple of 1/255 */
    int bits8 = 1;
    for (size_t i = 0; i < nv && bits8; i++) {
        double q = img.pixels[i] * 255.0;
        bits8 = fabs(q - floor(q + 0.5)) < 1e-3;
    }
    float *lin = malloc(nv * sizeof *lin);
    st = lin ? SP_OK : SP_ERROR_OUT_OF_MEMORY;
    for (size_t i = 0; lin && i < nv; i++)
        lin[i] = (float)srgb_decode(img.pixels[i]);
    for (int c = 0; st == SP_OK && c < 3; c++)
        if (noise_blocks(f, img.pixels, img.width, img.height, 3, c, bits8) != 0)
            st = SP_ERROR_OUT_OF_MEMORY;
    if (st == SP_OK && blur_edges(f, lin, img.width, img.height, 3) != 0)
        st = SP_ERROR_OUT_OF_MEMORY;
    free(lin);
    sp__image_free(&img);
    /* JPEG: the quantisation tables of the file */
    char *data = NULL;
    size_t len = 0;
    if (st == SP_OK && sp__read_file(path, &data, &len) == SP_OK) {
        int t[2][64], have[2], exact = 0;
        if (jpeg_tables((const unsigned char *)data, len, t, have) && have[0]) {
            int q = jpeg_quality(t, have, &exact);
            if (push_double(&f->qualities, &f->quality_count, &f->quality_cap, q) != 0)
                st = SP_ERROR_OUT_OF_MEMORY;
            f->quality_exact += exact;
        }
    }
    free(data);
    if (st == SP_OK)
        f->images++;
    return st;
}

/* --- results ------------------------------------------------------------------- */

static double quantile(double *v, size_t n, double p)
{
    qsort(v, n, sizeof *v, cmp_double);
    double x = p * (double)(n - 1);
    size_t i = (size_t)x;
    double fr = x - (double)i;
    return i + 1 < n ? v[i] * (1 - fr) + v[i + 1] * fr : v[n - 1];
}

sp_status sp_post_fit_get(const sp_post_fit *cf, sp_post_fit_result *out)
{
    /* an older caller's smaller struct gets the fields it knows; a newer
     * (larger) one is refused (render.h's rule for size-tagged structs) */
    if (!cf || !out || out->struct_size < sizeof(size_t) || out->struct_size > sizeof *out)
        return SP_ERROR_INVALID_ARGUMENT;
    size_t given = out->struct_size;
    sp_post_fit *f = (sp_post_fit *)cf; /* the level table is a cache */
    sp_post_fit_result r;
    memset(&r, 0, sizeof r);
    r.struct_size = sizeof r;
    r.images = f->images;
    r.full_well = FULL_WELL;
    if (levels(f) != 0)
        return SP_ERROR_OUT_OF_MEMORY;
    double a, b;
    r.noise_levels = f->level_count;
    for (size_t i = 0; i < f->level_count; i++)
        r.noise_blocks += f->level_blocks[i];
    if (noise_model(f, &a, &b)) {
        r.has_noise = 1;
        r.electrons = 1.0 / a;
        r.read_noise = sqrt(b) * r.electrons;
        r.iso = FULL_WELL * 100.0 / r.electrons;
    }
    if (f->sigma_count) {
        double *s = malloc(f->sigma_count * sizeof *s);
        if (!s)
            return SP_ERROR_OUT_OF_MEMORY;
        memcpy(s, f->sigmas, f->sigma_count * sizeof *s);
        r.has_blur = 1;
        r.blur_edges = f->sigma_count;
        /* the Gaussian of the stage: the fitted edge less nothing else (the
         * pixel's box is in the model) */
        r.blur_sigma = quantile(s, f->sigma_count, 0.5);
        r.blur_sigma_low = quantile(s, f->sigma_count, 0.25);
        r.blur_sigma_high = quantile(s, f->sigma_count, 0.75);
        free(s);
    }
    if (f->quality_count) {
        double *q = malloc(f->quality_count * sizeof *q);
        if (!q)
            return SP_ERROR_OUT_OF_MEMORY;
        memcpy(q, f->qualities, f->quality_count * sizeof *q);
        r.has_jpeg = 1;
        r.jpeg_images = f->quality_count;
        r.jpeg_exact = f->quality_exact;
        r.jpeg_quality = quantile(q, f->quality_count, 0.5);
        r.jpeg_quality_min = q[0];
        r.jpeg_quality_max = q[f->quality_count - 1];
        free(q);
    }
    r.struct_size = given;
    memcpy(out, &r, given);
    return SP_OK;
}

size_t sp_post_fit_level_count(const sp_post_fit *f)
{
    if (!f || levels((sp_post_fit *)f) != 0)
        return 0;
    return f->level_count;
}

sp_status sp_post_fit_level(const sp_post_fit *f, size_t level, double *mean, double *variance,
                            size_t *blocks)
{
    if (!f || level >= f->level_count)
        return SP_ERROR_INVALID_ARGUMENT;
    if (mean)
        *mean = f->level_mean[level];
    if (variance)
        *variance = f->level_var[level];
    if (blocks)
        *blocks = f->level_blocks[level];
    return SP_OK;
}

static void uniform(sp__buf *b, const char *field, double lo, double hi)
{
    char a[32], c[32];
    sp__format_double(a, lo);
    sp__format_double(c, hi);
    sp__buf_printf(b, "<%s><uniform min=\"%s\" max=\"%s\"/></%s>", field, a, c, field);
}

/* Three significant digits, for the parameters written. */
static double round3(double v)
{
    if (!(v != 0) || !isfinite(v))
        return v;
    double e = pow(10.0, floor(log10(fabs(v))) - 2);
    return floor(v / e + 0.5) * e;
}

sp_status sp_post_fit_xml(sp_post_fit *f, const char **out)
{
    if (!f || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    sp_post_fit_result r = SP_POST_FIT_RESULT_INIT;
    sp_status st = sp_post_fit_get(f, &r);
    if (st != SP_OK)
        return st;
    sp__buf b = {0};
    sp__buf_printf(&b, "<!-- synthpipe post-fit: %zu photos -->\n", r.images);
    if (r.has_noise) {
        sp__buf_printf(&b,
                       "<!-- noise: %zu flat blocks in %zu levels; var(x) = x/E + (r/E)^2 with "
                       "E = %.4g electrons per unit, read noise r = %.3g electrons: ISO %.4g at "
                       "full-well %.0f -->\n",
                       r.noise_blocks, r.noise_levels, r.electrons, r.read_noise, r.iso,
                       r.full_well);
        sp__buf_puts(&b, "<post name=\"sensor\" type=\"noise\">\n  ");
        uniform(&b, "iso", round3(0.9 * r.iso), round3(1.1 * r.iso));
        sp__buf_puts(&b, "\n  ");
        uniform(&b, "read-noise", round3(0.9 * r.read_noise), round3(1.1 * r.read_noise));
        sp__buf_puts(&b, "\n</post>\n");
    } else {
        sp__buf_printf(&b, "<!-- noise: not measurable (%zu flat blocks in %zu levels) -->\n",
                       r.noise_blocks, r.noise_levels);
    }
    if (r.has_blur) {
        sp__buf_printf(&b,
                       "<!-- blur: %zu edges; Gaussian sigma %.3g px (quartiles %.3g, %.3g) -->\n",
                       r.blur_edges, r.blur_sigma, r.blur_sigma_low, r.blur_sigma_high);
        double lo = fmin(r.blur_sigma_low, 0.9 * r.blur_sigma);
        double hi = fmax(r.blur_sigma_high, 1.1 * r.blur_sigma);
        sp__buf_puts(&b, "<post name=\"soft\" type=\"blur\">");
        uniform(&b, "sigma", round3(lo), round3(hi > 85 ? 85 : hi));
        sp__buf_puts(&b, "</post>\n");
    } else {
        sp__buf_puts(&b, "<!-- blur: no clean straight edge found -->\n");
    }
    if (r.has_jpeg) {
        sp__buf_printf(&b,
                       "<!-- jpeg: %zu JPEG photos, quality %.0f (from %.0f to %.0f; %zu with "
                       "libjpeg's tables exactly) -->\n",
                       r.jpeg_images, r.jpeg_quality, r.jpeg_quality_min, r.jpeg_quality_max,
                       r.jpeg_exact);
        double lo = fmin(r.jpeg_quality_min, floor(0.95 * r.jpeg_quality));
        double hi = fmax(r.jpeg_quality_max, ceil(1.05 * r.jpeg_quality));
        sp__buf_puts(&b, "<post name=\"jpg\" type=\"jpeg\">");
        uniform(&b, "quality", lo < 1 ? 1 : lo, hi > 100 ? 100 : hi);
        sp__buf_puts(&b, "</post>\n");
    } else {
        sp__buf_puts(&b, "<!-- jpeg: no JPEG photo -->\n");
    }
    if (b.failed) {
        sp__buf_free(&b);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    free(f->xml);
    f->xml = b.data;
    *out = f->xml;
    return SP_OK;
}
