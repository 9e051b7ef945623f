/*
 * blur.h - blur kernels of the image processing stage (docs/post.md):
 * Gaussian, motion (a line) and defocus (a disk whose radius follows the
 * depth pass: the thin-lens circle of confusion).
 *
 * Images are interleaved floats, `channels` per pixel, row-major, top row
 * first.  Every kernel is normalised to a sum of 1 (tested); pixels beyond
 * the border read the nearest border pixel (clamp to edge), so a constant
 * image stays constant.  Results depend only on the inputs: no threads, no
 * state.  Ownership: caller-owned buffers; `out` must not overlap `src`.
 */
#ifndef SP_POST_BLUR_H
#define SP_POST_BLUR_H

#include <stddef.h>
#include <stdint.h>

#include "base/internal.h"

/* Largest kernel radius, pixels (a larger request is refused). */
#define SP__BLUR_MAX_RADIUS 256

/*
 * sp__gaussian_kernel - the 1D Gaussian of standard deviation sigma (> 0,
 * pixels): taps -r..r with r = ceil(3 sigma) (at most SP__BLUR_MAX_RADIUS),
 * weights exp(-x^2 / (2 sigma^2)) normalised to sum 1.  Writes 2r+1 values
 * into w (room for 2 SP__BLUR_MAX_RADIUS + 1) and returns r.
 */
int sp__gaussian_kernel(double sigma, float *w);

/* Separable Gaussian blur of channels [first, first + count) (count 0: all);
 * the others are copied.  SP_ERROR_OUT_OF_MEMORY, SP_ERROR_INVALID_ARGUMENT
 * (sigma <= 0 or too large).  sigma < 1e-3 copies. */
sp_status sp__blur_gaussian(const float *src, float *out, uint32_t width, uint32_t height,
                            uint32_t channels, uint32_t first, uint32_t count, double sigma);

/*
 * sp__motion_kernel - a straight streak of `length` pixels (>= 0) at
 * `angle_deg` (0 = to the right, 90 = down the image), centred on the pixel:
 * the segment is sampled every 1/8 pixel and each sample spread bilinearly
 * over the grid; size x size weights (size = 2r + 1, r = ceil(length/2) + 1)
 * normalised to sum 1, row-major.  Returns r, or -1 for a length above
 * 2 SP__BLUR_MAX_RADIUS - 4.  Owned *kernel (free()), NULL on OOM (-2).
 */
int sp__motion_kernel(double length, double angle_deg, float **kernel);

/* Motion blur of every channel with sp__motion_kernel. */
sp_status sp__blur_motion(const float *src, float *out, uint32_t width, uint32_t height,
                          uint32_t channels, double length, double angle_deg);

/*
 * sp__defocus_radius - the circle of confusion's radius, pixels, at depth d
 * (metres along the view axis) for a lens focused at `focus` (> 0 metres)
 * whose blur radius for a point at infinity is `radius_inf` pixels:
 *     r = radius_inf * |d - focus| / d
 * (the thin lens: blur grows with |1/focus - 1/d|); d <= 0 or infinite (no
 * surface, the environment) gives radius_inf.  Capped at
 * SP__BLUR_MAX_RADIUS.
 */
double sp__defocus_radius(double d, double focus, double radius_inf);

/*
 * sp__blur_defocus - each output pixel the average of the source over the
 * disk of its own circle of confusion (depth[] per pixel, 1 value): disk
 * taps weighted by their coverage of the disk (clamp(r + 0.5 - dist, 0, 1),
 * a radius below 0.5 is the pixel itself), normalised.  A gather: each pixel
 * blurs by its own depth (documented approximation; no occlusion-aware
 * scattering).
 */
sp_status sp__blur_defocus(const float *src, const float *depth, float *out, uint32_t width,
                           uint32_t height, uint32_t channels, double focus, double radius_inf);

#endif
