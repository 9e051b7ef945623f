/*
 * sensor.h - the photometric part of the image processing stage
 * (docs/post.md): vignetting, exposure, sensor noise (shot + read), hot
 * pixels, a Bayer mosaic and its demosaicing, white balance, the tone curve
 * and saturation.  None of them moves a pixel, so no label pass changes.
 *
 * Images are RGB(A) floats, `channels` (3 or 4) per pixel, interleaved, row
 * major; alpha (channel 3) is never changed.  Linear values unless said.
 *
 * Randomness (noise, hot pixels) is counter-based: the value at pixel p,
 * channel c is a pure function of (seed, p, c), so results are identical
 * whatever the thread count or the order of work.
 */
#ifndef SP_POST_SENSOR_H
#define SP_POST_SENSOR_H

#include <stddef.h>
#include <stdint.h>

#include "base/internal.h"

/* out = in * 2^ev (colour channels). */
void sp__post_exposure(float *img, size_t pixels, uint32_t channels, double ev);

/* Per-channel gains (white balance as a diagonal matrix). */
void sp__post_white_balance(float *img, size_t pixels, uint32_t channels, const double gain[3]);

/*
 * sp__post_vignetting - darkening towards the corners: each pixel times
 *     v(rho) = max(0, 1 - strength * rho^exponent)
 * with rho the distance of the pixel centre from (cx, cy) over the largest
 * such distance of the image (the farthest corner: rho = 1).
 */
void sp__post_vignetting(float *img, uint32_t width, uint32_t height, uint32_t channels,
                         double cx, double cy, double strength, double exponent);

/* The sensor noise model (linear values, before the tone curve):
 *   electrons per unit value   E = full_well * 100 / iso
 *   recorded                   y = (Poisson(max(x, 0) * E) + Normal(0, read_noise)) / E
 * so  mean(y) = x,  var(y) = x / E + (read_noise / E)^2. */
typedef struct sp__noise_params {
    double iso;          /* > 0; 100 = base sensitivity */
    double full_well;    /* > 0: electrons at value 1 at ISO 100 */
    double read_noise;   /* >= 0: electrons (standard deviation) */
    uint32_t seed;
} sp__noise_params;

void sp__post_noise(float *img, size_t pixels, uint32_t channels, const sp__noise_params *p);

/* A deterministic Poisson variate of mean lambda (>= 0) from two uniforms
 * u1, u2 in [0,1): inversion below lambda 64, a rounded normal above
 * (mean lambda, variance lambda + 1/12).  Exposed for the tests. */
double sp__poisson(double lambda, double u1, double u2);

/* Hot pixels: a fraction `fraction` of the pixels (chosen by hash of seed
 * and pixel) gets `value` in every colour channel. */
void sp__post_hot_pixels(float *img, size_t pixels, uint32_t channels, double fraction,
                         double value, uint32_t seed);

/* Bayer mosaic (RGGB from the top-left pixel) and bilinear demosaicing back
 * to RGB: each pixel keeps the one channel its photosite records, the other
 * two are averages of the nearest photosites of their colour.  Needs a
 * scratch copy: SP_ERROR_OUT_OF_MEMORY. */
sp_status sp__post_bayer(float *img, uint32_t width, uint32_t height, uint32_t channels);

typedef enum sp__tone_curve {
    SP__TONE_SRGB = 0,     /* IEC 61966-2-1 (what synthpipe writes without <post>) */
    SP__TONE_GAMMA = 1,    /* v = x^(1/gamma) */
    SP__TONE_LINEAR = 2    /* no curve */
} sp__tone_curve;

/* The tone curve, linear -> display values (negative values clamp to 0). */
void sp__post_tone(float *img, size_t pixels, uint32_t channels, sp__tone_curve curve,
                   double gamma);

/* Saturation: c' = Y + s (c - Y), Y the Rec.709 luminance; s = 1 keeps,
 * 0 gives grey. */
void sp__post_saturation(float *img, size_t pixels, uint32_t channels, double s);

#endif
