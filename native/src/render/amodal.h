/*
 * amodal.h - the instance-alone ("amodal") labels of a frame (libsynthpipe
 * internal; docs/renderer.md#amodal-labels, docs/format-outputs.md).
 *
 * For every annotated object (a class id >= 1) the renderer traces the
 * camera rays through pixel centres against that object's geometry alone:
 * a TLAS holding only its instance, the object's own alpha cut-outs kept.
 * The rays are those of the index passes (the same sp__camera_ray, the same
 * pixel-centre rule: pixel (i, j) is covered when the ray through
 * (i + 0.5, j + 0.5) hits), so a pixel the instance pass gives to the object
 * is always covered here, and the counts compare exactly with the visible
 * ones.
 *
 * The rays are traced on the pixel grid of the frame extended beyond the
 * image at the same pitch: the overscan window is the frame with one image
 * width added left and right and one image height above and below
 * (3 W x 3 H pixels, grid columns -W .. 2W - 1, rows -H .. 2H - 1).  Only
 * the pixels of the object's projected bounding box (its model box's eight
 * corners projected, 2 pixels of margin; the whole window when a corner is
 * not in front of the camera) are traced: the projection of a box in front
 * of a pinhole camera lies in the box of its projected corners, so the
 * counts are those of the whole window.
 *
 * The grid is the output image's (the picture's: f->out_width x
 * f->out_height, K fx..skew); the rays are the film's at the same positions
 * (the film is larger with overscan, docs/post.md#overscan).
 *
 * With a geometric image processing stage (lens distortion, lateral
 * chromatic aberration: docs/post.md) the mask over the film is warped like
 * the instance pass (nearest neighbour through the same lens map, 0 where
 * the lens sees beyond the film), so `pixels` and the box are those of the
 * picture; `frame_pixels` counts the pinhole grid's pixel centres the lens
 * shows in the picture (distorted into it, on the branch the lens records),
 * `full_pixels` those of the window.
 *
 * Determinism: integer counts and boxes of fixed rays; rows are traced by
 * any number of threads and reduced in order: the same for any thread count.
 */
#ifndef SP_RENDER_AMODAL_H
#define SP_RENDER_AMODAL_H

#include <stddef.h>
#include <stdint.h>

#include "render/accel.h"
#include "synthpipe/status.h"

typedef struct sp_frame sp_frame;

typedef struct sp__amodal {
    int computed;                 /* 1: an annotated object; the fields below hold */
    uint64_t pixels;              /* covered pixels of the frame (the picture's geometry) */
    uint32_t x, y, width, height; /* their box (x, y of the top-left pixel); 0s when none */
    uint64_t frame_pixels;        /* covered pixels of the pinhole grid the picture shows */
    uint64_t full_pixels;         /* covered pixels of the pinhole overscan window */
    int clipped;                  /* the projected box reaches beyond the window:
                                     full_pixels counts only the window's part */
    uint8_t *mask;                /* the mask of the `pixels` over their box: width x
                                     height bytes, row-major, 1 covered (the COCO
                                     amodal_segmentation); NULL when pixels is 0 */
} sp__amodal;

/* Whether the labels cover an object of the scene (class id >= 1). */
int sp__amodal_annotated(const sp_frame *f, size_t object);

/* Compute f->amodal (one entry per object, scene order) after the passes are
 * rendered (and the image processing has run: its lens map is used).  The
 * objects' alpha cut-outs are the renderer's (sp__alpha_test).  Does
 * nothing when f->amodal is already there.  SP_ERROR_OUT_OF_MEMORY,
 * SP_ERROR_INVALID_INPUT (an Embree failure). */
sp_status sp__frame_amodal(sp_frame *f);
/* Release f->amodal (the film changed); NULL allowed. */
void sp__frame_amodal_free(sp_frame *f);

/* The pinhole instance-alone mask of one object over the frame: mask[j W + i]
 * = 1 where covered, else 0 (W x H bytes, caller-owned).  For tests. */
sp_status sp__frame_amodal_mask(const sp_frame *f, size_t object, uint8_t *mask);

#endif
