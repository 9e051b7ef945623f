/*
 * blur.c - Gaussian, motion and defocus blur (blur.h, docs/post.md).
 */
#include "post/blur.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static inline long clampl(long v, long lo, long hi) { return v < lo ? lo : v > hi ? hi : v; }

int sp__gaussian_kernel(double sigma, float *w)
{
    int r = (int)ceil(3.0 * sigma);
    if (r > SP__BLUR_MAX_RADIUS)
        r = SP__BLUR_MAX_RADIUS;
    if (r < 0)
        r = 0;
    double sum = 0, tmp[2 * SP__BLUR_MAX_RADIUS + 1];
    for (int i = -r; i <= r; i++)
        sum += tmp[i + r] = exp(-(double)i * i / (2.0 * sigma * sigma));
    for (int i = 0; i <= 2 * r; i++)
        w[i] = (float)(tmp[i] / sum);
    return r;
}

sp_status sp__blur_gaussian(const float *src, float *out, uint32_t width, uint32_t height,
                            uint32_t channels, uint32_t first, uint32_t count, double sigma)
{
    size_t n = (size_t)width * height * channels;
    if (!(sigma >= 0) || sigma > SP__BLUR_MAX_RADIUS / 3.0)
        return SP_ERROR_INVALID_ARGUMENT;
    memcpy(out, src, n * sizeof *out);
    if (sigma < 1e-3)
        return SP_OK;
    uint32_t c0 = count ? first : 0, c1 = count ? first + count : channels;
    if (c1 > channels)
        c1 = channels;
    float w[2 * SP__BLUR_MAX_RADIUS + 1];
    int r = sp__gaussian_kernel(sigma, w);
    float *tmp = malloc(n * sizeof *tmp);
    if (!tmp)
        return SP_ERROR_OUT_OF_MEMORY;
    memcpy(tmp, src, n * sizeof *tmp);
    long wm = (long)width - 1, hm = (long)height - 1;
    /* horizontal: src -> tmp */
    for (uint32_t y = 0; y < height; y++)
        for (uint32_t x = 0; x < width; x++)
            for (uint32_t c = c0; c < c1; c++) {
                double acc = 0;
                for (int k = -r; k <= r; k++) {
                    long xx = clampl((long)x + k, 0, wm);
                    acc += w[k + r] * src[((size_t)y * width + (size_t)xx) * channels + c];
                }
                tmp[((size_t)y * width + x) * channels + c] = (float)acc;
            }
    /* vertical: tmp -> out */
    for (uint32_t y = 0; y < height; y++)
        for (uint32_t x = 0; x < width; x++)
            for (uint32_t c = c0; c < c1; c++) {
                double acc = 0;
                for (int k = -r; k <= r; k++) {
                    long yy = clampl((long)y + k, 0, hm);
                    acc += w[k + r] * tmp[((size_t)yy * width + x) * channels + c];
                }
                out[((size_t)y * width + x) * channels + c] = (float)acc;
            }
    free(tmp);
    return SP_OK;
}

int sp__motion_kernel(double length, double angle_deg, float **kernel)
{
    *kernel = NULL;
    if (!(length >= 0) || length > 2.0 * SP__BLUR_MAX_RADIUS - 4)
        return -1;
    int r = (int)ceil(length / 2) + 1, size = 2 * r + 1;
    double *acc = calloc((size_t)size * size, sizeof *acc);
    float *k = malloc((size_t)size * size * sizeof *k);
    if (!acc || !k) {
        free(acc);
        free(k);
        return -2;
    }
    double a = angle_deg * (SP__PI_D / 180.0), dx = cos(a), dy = sin(a);
    int steps = (int)ceil(length * 8);
    for (int s = 0; s <= steps; s++) {
        double t = steps ? (double)s / steps - 0.5 : 0.0;
        double px = r + t * length * dx, py = r + t * length * dy;
        double fx = floor(px), fy = floor(py), tx = px - fx, ty = py - fy;
        int ix = (int)fx, iy = (int)fy;
        double wts[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
        int ox[4] = {0, 1, 0, 1}, oy[4] = {0, 0, 1, 1};
        for (int q = 0; q < 4; q++) {
            int xx = ix + ox[q], yy = iy + oy[q];
            if (xx >= 0 && yy >= 0 && xx < size && yy < size)
                acc[(size_t)yy * size + xx] += wts[q];
        }
    }
    double sum = 0;
    for (int i = 0; i < size * size; i++)
        sum += acc[i];
    for (int i = 0; i < size * size; i++)
        k[i] = (float)(acc[i] / sum);
    free(acc);
    *kernel = k;
    return r;
}

sp_status sp__blur_motion(const float *src, float *out, uint32_t width, uint32_t height,
                          uint32_t channels, double length, double angle_deg)
{
    float *k;
    int r = sp__motion_kernel(length, angle_deg, &k);
    if (r == -1)
        return SP_ERROR_INVALID_ARGUMENT;
    if (r < 0)
        return SP_ERROR_OUT_OF_MEMORY;
    int size = 2 * r + 1;
    long wm = (long)width - 1, hm = (long)height - 1;
    for (uint32_t y = 0; y < height; y++)
        for (uint32_t x = 0; x < width; x++)
            for (uint32_t c = 0; c < channels; c++) {
                double acc = 0;
                for (int j = 0; j < size; j++) {
                    long yy = clampl((long)y + j - r, 0, hm);
                    for (int i = 0; i < size; i++) {
                        float wt = k[(size_t)j * size + i];
                        if (wt == 0.0f)
                            continue;
                        long xx = clampl((long)x + i - r, 0, wm);
                        acc += wt * src[((size_t)yy * width + (size_t)xx) * channels + c];
                    }
                }
                out[((size_t)y * width + x) * channels + c] = (float)acc;
            }
    free(k);
    return SP_OK;
}

double sp__defocus_radius(double d, double focus, double radius_inf)
{
    double r = (d > 0 && isfinite(d)) ? radius_inf * fabs(d - focus) / d : radius_inf;
    return r > SP__BLUR_MAX_RADIUS ? SP__BLUR_MAX_RADIUS : r;
}

sp_status sp__blur_defocus(const float *src, const float *depth, float *out, uint32_t width,
                           uint32_t height, uint32_t channels, double focus, double radius_inf)
{
    if (!(focus > 0) || !(radius_inf >= 0) || !depth)
        return SP_ERROR_INVALID_ARGUMENT;
    long wm = (long)width - 1, hm = (long)height - 1;
    double *acc = malloc(channels * sizeof *acc);
    if (!acc)
        return SP_ERROR_OUT_OF_MEMORY;
    for (uint32_t y = 0; y < height; y++)
        for (uint32_t x = 0; x < width; x++) {
            size_t p = (size_t)y * width + x;
            double r = sp__defocus_radius(depth[p], focus, radius_inf);
            if (r < 0.5) {
                memcpy(out + p * channels, src + p * channels, channels * sizeof *out);
                continue;
            }
            int ri = (int)ceil(r + 0.5);
            double wsum = 0;
            for (uint32_t c = 0; c < channels; c++)
                acc[c] = 0;
            for (int j = -ri; j <= ri; j++)
                for (int i = -ri; i <= ri; i++) {
                    double wgt = r + 0.5 - sqrt((double)i * i + (double)j * j);
                    if (wgt <= 0)
                        continue;
                    if (wgt > 1)
                        wgt = 1;
                    long xx = clampl((long)x + i, 0, wm), yy = clampl((long)y + j, 0, hm);
                    const float *s = src + ((size_t)yy * width + (size_t)xx) * channels;
                    for (uint32_t c = 0; c < channels; c++)
                        acc[c] += wgt * s[c];
                    wsum += wgt;
                }
            for (uint32_t c = 0; c < channels; c++)
                out[p * channels + c] = (float)(acc[c] / wsum);
        }
    free(acc);
    return SP_OK;
}
