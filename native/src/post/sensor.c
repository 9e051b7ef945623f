/*
 * sensor.c - photometric post effects (sensor.h, docs/post.md).
 */
#include "post/sensor.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "io/image_io.h"
#include "dataset/sequence_internal.h"

/* A uniform in [0,1) from a counter: 53 bits of the hash. */
static inline double uniform(uint64_t seed, uint64_t pixel, uint64_t stream)
{
    uint64_t h = sp__hash64(seed ^ sp__hash64((pixel << 8) ^ stream));
    return (double)(h >> 11) * (1.0 / 9007199254740992.0);
}

static inline uint32_t colour_channels(uint32_t channels) { return channels < 3 ? channels : 3; }

void sp__post_exposure(float *img, size_t pixels, uint32_t channels, double ev)
{
    float m = (float)exp2(ev);
    uint32_t cc = colour_channels(channels);
    for (size_t p = 0; p < pixels; p++)
        for (uint32_t c = 0; c < cc; c++)
            img[p * channels + c] *= m;
}

void sp__post_white_balance(float *img, size_t pixels, uint32_t channels, const double gain[3])
{
    uint32_t cc = colour_channels(channels);
    for (size_t p = 0; p < pixels; p++)
        for (uint32_t c = 0; c < cc; c++)
            img[p * channels + c] *= (float)gain[c];
}

void sp__post_vignetting(float *img, uint32_t width, uint32_t height, uint32_t channels,
                         double cx, double cy, double strength, double exponent)
{
    double dx = fmax(cx, width - cx), dy = fmax(cy, height - cy);
    double rmax = sqrt(dx * dx + dy * dy);
    uint32_t cc = colour_channels(channels);
    for (uint32_t y = 0; y < height; y++)
        for (uint32_t x = 0; x < width; x++) {
            double ex = x + 0.5 - cx, ey = y + 0.5 - cy;
            double rho = rmax > 0 ? sqrt(ex * ex + ey * ey) / rmax : 0;
            float v = (float)fmax(0.0, 1.0 - strength * pow(rho, exponent));
            float *px = img + ((size_t)y * width + x) * channels;
            for (uint32_t c = 0; c < cc; c++)
                px[c] *= v;
        }
}

double sp__poisson(double lambda, double u1, double u2)
{
    if (!(lambda > 0))
        return 0;
    if (lambda < 64) {
        /* inversion: the smallest k with CDF(k) > u1 */
        double pk = exp(-lambda), cdf = pk;
        int k = 0;
        while (u1 >= cdf && k < 1000) {
            k++;
            pk *= lambda / k;
            cdf += pk;
        }
        return k;
    }
    /* Box-Muller normal, rounded to the nearest count */
    double z = sqrt(-2.0 * log1p(-u1)) * cos(2.0 * SP__PI_D * u2);
    double k = floor(lambda + sqrt(lambda) * z + 0.5);
    return k < 0 ? 0 : k;
}

void sp__post_noise(float *img, size_t pixels, uint32_t channels, const sp__noise_params *p)
{
    double e = p->full_well * 100.0 / p->iso;
    uint32_t cc = colour_channels(channels);
    for (size_t q = 0; q < pixels; q++)
        for (uint32_t c = 0; c < cc; c++) {
            float *v = img + q * channels + c;
            double x = *v > 0 ? *v : 0;
            double k = sp__poisson(x * e, uniform(p->seed, q, 4 * c), uniform(p->seed, q, 4 * c + 1));
            double u1 = uniform(p->seed, q, 4 * c + 2), u2 = uniform(p->seed, q, 4 * c + 3);
            double z = sqrt(-2.0 * log1p(-u1)) * cos(2.0 * SP__PI_D * u2);
            *v = (float)((k + p->read_noise * z) / e);
        }
}

void sp__post_hot_pixels(float *img, size_t pixels, uint32_t channels, double fraction,
                         double value, uint32_t seed)
{
    uint32_t cc = colour_channels(channels);
    for (size_t q = 0; q < pixels; q++)
        if (uniform(seed, q, 200) < fraction)
            for (uint32_t c = 0; c < cc; c++)
                img[q * channels + c] = (float)value;
}

/* The colour a photosite at (x, y) records in RGGB. */
static inline int bayer_colour(uint32_t x, uint32_t y)
{
    return (y & 1) == 0 ? ((x & 1) == 0 ? 0 : 1) : ((x & 1) == 0 ? 1 : 2);
}

sp_status sp__post_bayer(float *img, uint32_t width, uint32_t height, uint32_t channels)
{
    if (channels < 3)
        return SP_ERROR_INVALID_ARGUMENT;
    size_t n = (size_t)width * height;
    float *raw = malloc(n * sizeof *raw);
    if (!raw)
        return SP_ERROR_OUT_OF_MEMORY;
    for (uint32_t y = 0; y < height; y++)
        for (uint32_t x = 0; x < width; x++)
            raw[(size_t)y * width + x] = img[((size_t)y * width + x) * channels + bayer_colour(x, y)];
    for (uint32_t y = 0; y < height; y++)
        for (uint32_t x = 0; x < width; x++) {
            float *px = img + ((size_t)y * width + x) * channels;
            int own = bayer_colour(x, y);
            for (int c = 0; c < 3; c++) {
                if (c == own) {
                    px[c] = raw[(size_t)y * width + x];
                    continue;
                }
                /* average of the photosites of colour c in the 3x3 neighbourhood */
                double sum = 0;
                int cnt = 0;
                for (int j = -1; j <= 1; j++)
                    for (int i = -1; i <= 1; i++) {
                        long xx = (long)x + i, yy = (long)y + j;
                        if (xx < 0 || yy < 0 || xx >= (long)width || yy >= (long)height)
                            continue;
                        if (bayer_colour((uint32_t)xx, (uint32_t)yy) != c)
                            continue;
                        sum += raw[(size_t)yy * width + (size_t)xx];
                        cnt++;
                    }
                px[c] = cnt ? (float)(sum / cnt) : px[c];
            }
        }
    free(raw);
    return SP_OK;
}

void sp__post_tone(float *img, size_t pixels, uint32_t channels, sp__tone_curve curve,
                   double gamma)
{
    uint32_t cc = colour_channels(channels);
    for (size_t p = 0; p < pixels; p++)
        for (uint32_t c = 0; c < cc; c++) {
            float *v = img + p * channels + c;
            float x = *v > 0 ? *v : 0.0f;
            switch (curve) {
            case SP__TONE_SRGB:
                *v = sp__linear_to_srgb(x);
                break;
            case SP__TONE_GAMMA:
                *v = (float)pow(x, 1.0 / gamma);
                break;
            case SP__TONE_LINEAR:
            default:
                *v = x;
                break;
            }
        }
}

void sp__post_saturation(float *img, size_t pixels, uint32_t channels, double s)
{
    if (channels < 3)
        return;
    for (size_t p = 0; p < pixels; p++) {
        float *px = img + p * channels;
        double y = 0.2126 * px[0] + 0.7152 * px[1] + 0.0722 * px[2];
        for (int c = 0; c < 3; c++)
            px[c] = (float)(y + s * (px[c] - y));
    }
}
