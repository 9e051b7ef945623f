/*
 * lens.h - lens models of the image processing stage (docs/post.md): the
 * OpenCV / Brown-Conrady model (k1..k6 rational radial, p1 p2 tangential)
 * and the OpenCV fisheye model (k1..k4), their inverses, and the warp of a
 * pinhole rendering into the image the real lens would record.
 *
 * Coordinates.  A camera is the pinhole calibration K of the scene
 * (docs/format-scene.md, <camera projection>) in synthpipe's pixel
 * convention: pixel (i, j) covers [i, i+1) x [j, j+1), its centre is
 * (i + 0.5, j + 0.5).  OpenCV puts pixel centres at integer coordinates: an
 * OpenCV calibration has cx_opencv = cx - 0.5, cy_opencv = cy - 0.5, and
 * everything else (fx, fy, the coefficients) is the same.  Normalised
 * coordinates are those of OpenCV: x = X/Z, y = Y/Z with y down.
 *
 *   brown:   r2 = x^2 + y^2
 *            radial = (1 + k1 r2 + k2 r2^2 + k3 r2^3) / (1 + k4 r2 + k5 r2^2 + k6 r2^3)
 *            xd = x radial + 2 p1 x y + p2 (r2 + 2 x^2)
 *            yd = y radial + p1 (r2 + 2 y^2) + 2 p2 x y
 *   fisheye: r = sqrt(x^2 + y^2), t = atan(r),
 *            td = t (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8)
 *            xd = x td / r,  yd = y td / r          (xd = x, yd = y at r = 0)
 *   pixel:   u = fx xd + skew yd + cx,  v = fy yd + cy
 *
 * (cv2.projectPoints ignores the skew term; with skew 0 both agree.)
 *
 * Ownership: plain values; the warp reads and writes caller-owned buffers.
 */
#ifndef SP_POST_LENS_H
#define SP_POST_LENS_H

#include <stddef.h>
#include <stdint.h>

typedef enum sp__lens_model {
    SP__LENS_NONE = 0,      /* pinhole: no distortion */
    SP__LENS_BROWN = 1,     /* OpenCV's default model */
    SP__LENS_FISHEYE = 2    /* cv2.fisheye (Kannala-Brandt, 4 coefficients) */
} sp__lens_model;

typedef struct sp__lens {
    sp__lens_model model;
    /* brown: k[0..5] = k1..k6, p[0..1] = p1 p2; fisheye: k[0..3] = k1..k4 */
    double k[6];
    double p[2];
} sp__lens;

typedef struct sp__pinhole {
    double fx, fy, cx, cy, skew;   /* synthpipe convention (see above) */
} sp__pinhole;

/* The Brown-Conrady lens of OpenCV's five coefficients, in OpenCV's order
 * k1 k2 p1 p2 k3 (a background's distortion, docs/format-database.md). */
void sp__lens_brown5(const double coefficients[5], sp__lens *lens);

/* Normalised undistorted (x, y) -> normalised distorted (xd, yd). */
void sp__lens_distort(const sp__lens *lens, double x, double y, double *xd, double *yd);

/*
 * sp__lens_undistort - the inverse: normalised distorted (xd, yd) -> the
 * undistorted (x, y) that sp__lens_distort maps onto it, by Newton's method
 * from (xd, yd) (analytic Jacobian, at most 50 steps, until the residual is
 * below 1e-12).  Returns 0 on success, -1 where the model has no inverse
 * near (xd, yd) (beyond the fold of a strong barrel distortion: the lens
 * records nothing there), and then (x, y) are NaN.
 */
int sp__lens_undistort(const sp__lens *lens, double xd, double yd, double *x, double *y);

/* Pixel of the pinhole image -> pixel where the lens puts the same ray. */
void sp__lens_distort_pixel(const sp__lens *lens, const sp__pinhole *k, double u, double v,
                            double *ud, double *vd);
/* The inverse; returns 0, or -1 where there is none (outputs NaN). */
int sp__lens_undistort_pixel(const sp__lens *lens, const sp__pinhole *k, double ud, double vd,
                             double *u, double *v);

/*
 * sp__lens_map - for every output pixel centre (i + 0.5, j + 0.5) of a
 * width x height image, the source position in the pinhole image (pixel
 * units, same convention) that the output shows: map[2 (j width + i)] = u,
 * [.. + 1] = v, after a radial scale about (cx, cy) by 1/scale (lateral
 * chromatic aberration: a channel magnified by `scale`; 1 for none) and the
 * inverse lens model.  Positions with no inverse are NaN.  `map` holds
 * 2 width height floats (caller-owned).
 */
void sp__lens_map(const sp__lens *lens, const sp__pinhole *k, double scale,
                  uint32_t width, uint32_t height, float *map);

/* How a layer is resampled through a map. */
typedef enum sp__warp_filter {
    SP__WARP_BILINEAR = 0,  /* colour: bilinear, edge-clamped inside the image */
    SP__WARP_NEAREST = 1    /* ids, depth, normals: the source pixel the position
                               falls in (never a blend of two values) */
} sp__warp_filter;

/*
 * sp__warp - out[pixel][c] for c in [0, channels) from src through map
 * (sp__lens_map), src and out interleaved, `channels` values per pixel,
 * row-major, top row first, width x height both.  A position outside the
 * source image (by more than half a pixel, for bilinear: outside
 * [0, width] x [0, height]) or NaN gives `outside` in every channel.
 * Only channel `first` .. first + count - 1 are written when count > 0
 * (per-channel maps of chromatic aberration); count 0 writes all.
 * src and out must not overlap.
 */
void sp__warp(const float *src, float *out, uint32_t width, uint32_t height,
              uint32_t channels, uint32_t first, uint32_t count, const float *map,
              sp__warp_filter filter, float outside);

/*
 * sp__warp_region - sp__warp from a source image that covers another
 * region of the output's pixel grid than the output itself (an overscanned
 * render): source pixel (i, j), i < src_width, j < src_height, is pixel
 * (i + src_x0, j + src_y0) of the output's grid, whose positions `map`
 * holds (sp__lens_map of the output camera).  out is width x height.  A
 * position outside [src_x0, src_x0 + src_width] x [src_y0, src_y0 +
 * src_height] or NaN gives `outside`; bilinear taps are clamped to the
 * source.  The weights and the nearest pixel are computed in the output's
 * coordinates, so the result does not depend on how far the source
 * reaches beyond what the map reads.  sp__warp is this with the source the
 * output's own region (src_x0 = src_y0 = 0, the same size).
 */
void sp__warp_region(const float *src, uint32_t src_width, uint32_t src_height, int32_t src_x0,
                     int32_t src_y0, float *out, uint32_t width, uint32_t height,
                     uint32_t channels, uint32_t first, uint32_t count, const float *map,
                     sp__warp_filter filter, float outside);

/*
 * sp__warp_nearest_pixel - the source pixel SP__WARP_NEAREST takes for the
 * map position (u, v) (output grid coordinates) from a source region as in
 * sp__warp_region: returns 1 and its index j * src_width + i, or 0 when the
 * position is outside (or NaN).
 */
int sp__warp_nearest_pixel(float u, float v, uint32_t src_width, uint32_t src_height,
                           int32_t src_x0, int32_t src_y0, size_t *index);

/*
 * sp__lens_overscan - how far beyond the width x height output image a
 * pinhole render must reach for the lens (and the radial scales of lateral
 * chromatic aberration: `scales`, `nscales` of them, each a channel
 * magnified as in sp__lens_map; 1.0 is the lens alone) to find every
 * output pixel's source: margin[0..3] = whole pixels left, top, right,
 * bottom.  The inverse model is evaluated at every pixel centre of the
 * border rows and columns (the source region of a lens's image is bounded
 * by the image of its border) and, for lenses that are not one-to-one, of
 * a grid inside (every 8th pixel; sparser, a power of 2, beyond 65536
 * points); a source position outside the image
 * [0, width] x [0, height] widens the margin on its side to reach it, plus
 * 2 pixels (the bilinear taps and the float rounding of the map).  No
 * margin when every source lies in the image (e.g. pincushion
 * distortion); margins are capped at max_x (left, right) and max_y (top,
 * bottom): beyond, the output stays unfilled.  Positions where the model
 * has no inverse (beyond the fold of a strong barrel) are skipped: the lens
 * records nothing there.  Deterministic: a function of its arguments.
 */
void sp__lens_overscan(const sp__lens *lens, const sp__pinhole *k, const double *scales,
                       size_t nscales, uint32_t width, uint32_t height, uint32_t max_x,
                       uint32_t max_y, uint32_t margin[4]);

#endif
