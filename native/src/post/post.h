/*
 * post.h - the image processing stage (paper, figure 2 "Image Processing";
 * docs/post.md): a camera/sensor model applied to a rendered frame, with the
 * label passes kept consistent.
 *
 * A frame's layers: the linear RGBA beauty and the ground-truth passes
 * (depth, normal, albedo, instance / class / material ids).  Effects run in
 * a fixed order (documented in docs/post.md), each only when enabled:
 *
 *   optics      1 lens distortion (brown or fisheye)     geometric
 *               2 lateral chromatic aberration           geometric (labels follow green)
 *               3 defocus blur (depth pass)              photometric
 *               4 motion blur                            photometric
 *               5 Gaussian blur                          photometric
 *               6 longitudinal chromatic aberration      photometric
 *               7 vignetting                             photometric
 *   sensor      8 exposure
 *               9 noise (shot + read)
 *              10 hot pixels
 *              11 Bayer mosaic + demosaic
 *   processing 12 white balance
 *              13 tone curve (linear -> display)
 *              14 saturation
 *              15 JPEG re-encoding (by the image writer, at the quality)
 *
 * Geometric effects warp every pass: the beauty bilinearly, depth, normal,
 * albedo and ids with nearest-neighbour sampling (ids are never blended);
 * pixels the lens does not see get alpha 0 and id 0.  Photometric effects
 * leave the passes alone.  After the stage the beauty holds display values
 * when a tone curve ran (`display` is set), linear values otherwise.
 *
 * Ownership: sp__post_layers points at caller-owned buffers, which the
 * stage replaces in place (same sizes).
 */
#ifndef SP_POST_POST_H
#define SP_POST_POST_H

#include <stddef.h>
#include <stdint.h>

#include "base/internal.h"
#include "dataset/post_types.h"
#include "post/lens.h"
#include "post/sensor.h"

/* The kinds, their names and fields: dataset/post_types.h. */

/* Every parameter of the stage; `enabled` says which effects run. */
typedef struct sp__post_params {
    unsigned enabled;            /* bit (1u << kind) */
    sp__lens lens;               /* distortion */
    double ca_scale[2];          /* lateral CA: red and blue magnification (green 1) */
    double defocus_focus;        /* metres */
    double defocus_radius;       /* pixels, for a point at infinity */
    double motion_length;        /* pixels */
    double motion_angle;         /* degrees */
    double blur_sigma;           /* pixels */
    double lca_sigma[3];         /* longitudinal CA: per-channel Gaussian sigma, pixels */
    double vignetting_strength;  /* [0,1] */
    double vignetting_exponent;  /* > 0 */
    double exposure_ev;
    sp__noise_params noise;
    double hot_fraction, hot_value;
    uint32_t hot_seed;
    double wb_gain[3];
    sp__tone_curve tone;
    double tone_gamma;
    double saturation;
    int jpeg_quality;            /* 1..100 */
} sp__post_params;

/* Defaults of every parameter (each effect disabled): the defaults of the
 * fields in dataset/post_types.c. */
void sp__post_params_default(sp__post_params *p);

/*
 * sp__post_params_set - enable `kind` with its fields (in the order of its
 * table in dataset/post_types.c, field_count of them) and the index of its
 * attribute's choice (distortion model, tone curve; 0 for the others).
 * Values are taken as they are: the scene reader checks their ranges.
 */
void sp__post_params_set(sp__post_params *p, sp__post_kind kind, int choice,
                         const double *field);

typedef struct sp__post_layers {
    uint32_t width, height;
    float *rgba;         /* 4 per pixel, linear (premultiplied alpha) */
    float *depth;        /* 1 per pixel, or NULL */
    float *normal;       /* 3 per pixel, or NULL */
    float *albedo;       /* 3 per pixel, or NULL */
    float *ids[3];       /* instance, class, material: 1 per pixel, or NULL */
    sp__pinhole camera;  /* the render's K */
    int display;         /* out: 1 when the beauty holds display values */
} sp__post_layers;

/* Apply the stage.  SP_ERROR_OUT_OF_MEMORY, SP_ERROR_INVALID_ARGUMENT (a
 * parameter outside its range: the scene reader checks them first). */
sp_status sp__post_apply(const sp__post_params *p, sp__post_layers *layers);

/* Whether the enabled effects move pixels (labels must be recomputed). */
int sp__post_is_geometric(const sp__post_params *p);

/*
 * The rendered layers the stage starts from when they cover more of the
 * image grid than the output (overscan, docs/post.md#overscan): source
 * pixel (i, j) is pixel (i + x0, j + y0) of the output's grid (x0, y0 <= 0:
 * minus the left and top margins).  Any pass may be NULL (then its output
 * layer is left alone); the buffers are only read.
 */
typedef struct sp__post_source {
    uint32_t width, height;
    int32_t x0, y0;
    const float *rgba, *depth, *normal, *albedo, *ids[3];
} sp__post_source;

/*
 * sp__post_apply_from - the stage from `src` into `out`: the geometric
 * effects resample the source region into out's width x height (through the
 * maps of out->camera, the output's K), or, without them, out is the output
 * region cut from the source; then the other effects run on out as in
 * sp__post_apply.  out's buffers are caller-owned, out->width x
 * out->height pixels (a layer of out is written only when src has it); src
 * and out must not overlap.  The output region must lie inside the source
 * (x0, y0 <= 0, x0 + width >= out width, ...): SP_ERROR_INVALID_ARGUMENT
 * otherwise.
 */
sp_status sp__post_apply_from(const sp__post_params *p, const sp__post_source *src,
                              sp__post_layers *out);

/*
 * sp__post_overscan - the margins (left, top, right, bottom, whole pixels)
 * a render of out width x height with pinhole K `k` needs around it for the
 * geometric effects of p (sp__lens_overscan with the lens and the red and
 * blue magnifications of lateral chromatic aberration), each at most the
 * image's own width (height); all 0 without geometric effects.
 */
void sp__post_overscan(const sp__post_params *p, const sp__pinhole *k, uint32_t width,
                       uint32_t height, uint32_t margin[4]);

/*
 * sp__post_scratch_bytes - the most bytes of working buffers sp__post_apply
 * or sp__post_apply_from allocate at once for p on an output of `pixels`
 * pixels (its maps and copies; the caller's layers not counted).  For the
 * frame's up-front memory estimate.
 */
size_t sp__post_scratch_bytes(const sp__post_params *p, size_t pixels);

#endif
