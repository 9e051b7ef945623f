/*
 * synthpipe/post_fit.h - estimating the image processing stage's sensor
 * parameters from real photos (`synthpipe post-fit`, docs/post.md "Matching
 * a real dataset").
 *
 *   sp_post_fit *fit;  sp_post_fit_new(&fit);
 *   for each photo:  sp_post_fit_add(fit, path, diag);
 *   sp_post_fit_result r = SP_POST_FIT_RESULT_INIT;  sp_post_fit_get(fit, &r);
 *   const char *xml;  sp_post_fit_xml(fit, &xml);  puts(xml);
 *   sp_post_fit_free(fit);
 *
 * What is estimated (the stage's own models, docs/post.md):
 *   noise   the signal-dependent model of <post type="noise">,
 *           var(x) = x / E + (read / E)^2 in linear values, from the
 *           residual variance of flat 8x8 blocks (a plane removed) per
 *           intensity level, the picture's values decoded from sRGB and the
 *           8-bit quantisation's variance taken off; E electrons per unit
 *           value gives the ISO at the default full well (10000 electrons
 *           at value 1 at ISO 100): iso = 10000 * 100 / E;
 *   blur    the Gaussian sigma of <post type="blur">: at straight
 *           high-contrast edges, the edge profile (the pixels' signed
 *           distances to the edge line fitted to the row- or column-wise
 *           gradient centroids) fitted by a step through a Gaussian and the
 *           pixel's box; the median over the edges;
 *   jpeg    the quality of <post type="jpeg">: the JPEG file's luminance
 *           and chrominance quantisation tables against libjpeg's scaling
 *           of the standard (Annex K) tables, the quality of the closest.
 * Photos are pooled: they are assumed to come from one camera.
 *
 * Ownership: a fit owns what it gathered and the text sp_post_fit_xml()
 * returns (valid until the next sp_post_fit_add(), sp_post_fit_xml() or
 * sp_post_fit_free()).  A fit is used by one thread at a time.
 */
#ifndef SYNTHPIPE_POST_FIT_H
#define SYNTHPIPE_POST_FIT_H

#include <stddef.h>
#include <stdint.h>

#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sp_post_fit sp_post_fit;

sp_status sp_post_fit_new(sp_post_fit **out);
void sp_post_fit_free(sp_post_fit *fit);   /* NULL is allowed */

/* Add one photo (any 8- or 16-bit file OpenImageIO reads; sRGB-encoded).
 * A file that cannot be read goes to diag and gives SP_ERROR_INVALID_INPUT
 * (SP_ERROR_IO when it is missing); the fit keeps the earlier photos. */
sp_status sp_post_fit_add(sp_post_fit *fit, const char *path, sp_diagnostics *diag);

/* The estimates.  Size-tagged (struct_size, as the option structs of
 * render.h): fields are only ever appended; a caller built against an older
 * header gets the fields it knows, a struct_size larger than this library's
 * is refused (SP_ERROR_INVALID_ARGUMENT).  Version 1: the layout below. */
typedef struct sp_post_fit_result {
    size_t struct_size;        /* sizeof(sp_post_fit_result) */
    size_t images;             /* photos added */
    /* noise: has_noise 0 when fewer than two intensity levels had enough
     * flat blocks or the noise is below the quantisation's */
    int has_noise;
    double electrons;          /* E, electrons per unit linear value */
    double read_noise;         /* electrons (standard deviation) */
    double iso;                /* at full_well */
    double full_well;          /* 10000, the stage's default */
    size_t noise_blocks;       /* flat blocks used */
    size_t noise_levels;       /* intensity levels with enough of them */
    /* blur: has_blur 0 when no edge qualified */
    int has_blur;
    double blur_sigma;         /* pixels: the median over the edges */
    double blur_sigma_low, blur_sigma_high;  /* its quartiles */
    size_t blur_edges;
    /* JPEG: has_jpeg 0 when no photo was a JPEG */
    int has_jpeg;
    double jpeg_quality;       /* the median over the JPEG photos */
    double jpeg_quality_min, jpeg_quality_max;
    size_t jpeg_images;
    size_t jpeg_exact;         /* photos whose tables equal libjpeg's at that quality */
} sp_post_fit_result;

#define SP_POST_FIT_RESULT_INIT { sizeof(sp_post_fit_result), 0, 0, 0, 0, 0, 0, 0, 0, 0, \
                                  0, 0, 0, 0, 0, 0, 0, 0, 0, 0 }

sp_status sp_post_fit_get(const sp_post_fit *fit, sp_post_fit_result *out);

/* The noise measured per intensity level (for reports): `level` < count,
 * the level's mean linear value, the variance of the noise there (linear
 * values squared) and the number of blocks. */
size_t sp_post_fit_level_count(const sp_post_fit *fit);
sp_status sp_post_fit_level(const sp_post_fit *fit, size_t level, double *mean,
                            double *variance, size_t *blocks);

/* The estimates as <post> elements of a scenario (docs/format-scenario.md),
 * each parameter a uniform distribution centred on the estimate (+-10 %, or
 * the spread over the photos when wider), preceded by a comment with the
 * figures.  The text belongs to the fit (see Ownership). */
sp_status sp_post_fit_xml(sp_post_fit *fit, const char **out);

#ifdef __cplusplus
}
#endif
#endif
