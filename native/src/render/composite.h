/*
 * composite.h - rendered objects composited into a real photo (the scene's
 * <background>, issue 12; docs/compositing.md#the-composite).
 *
 * A frame with a background keeps, besides the usual film, the sum of the
 * radiance of the camera samples whose camera ray hit no object (they saw
 * the environment, or went through the shadow catcher), so that the objects
 * over a transparent film are known exactly:
 *
 *   fg    = (sum of all samples - sum of those samples) / n     (premultiplied)
 *   alpha = the coverage (Combined.A)
 *
 * and, at the post stage (sp__frame_post), the picture is
 *
 *   composite = fg + (1 - alpha) * S * photo
 *
 * with S the Shadow Catcher pass (1 without a catcher) and the photo read
 * linear (sRGB files decoded; EXR as stored), after the background's lens
 * distortion has warped fg, S and the label passes from the film (rendered
 * with the overscan the lens needs) into the photo-sized picture (the post
 * stage's warp, docs/post.md#overscan) and the photo's depth map has hidden what lies behind real
 * surfaces (render_internal.h's post_* passes then hold the visible labels).
 *
 * Ownership: the frame owns its sp__composite (sp_frame.composite, NULL
 * without a background); everything in it belongs to it.
 */
#ifndef SP_RENDER_COMPOSITE_H
#define SP_RENDER_COMPOSITE_H

#include <stddef.h>
#include <stdint.h>

#include "io/coco_read.h"
#include "synthpipe/kitti.h"
#include "synthpipe/render.h"
#include "synthpipe/status.h"

/* A real surface of the depth map hides an inserted object (or the shadow
 * on the catcher) at a pixel when it is nearer than the object's depth by
 * more than this fraction of that depth. */
#define SP__COMPOSITE_DEPTH_TOLERANCE 0.01

typedef struct sp__composite {
    uint32_t width, height;
    /* the background's files, through the renderer's resource cache
     * (sp__composite_load; docs/renderer.md#resource-cache): the values are
     * the cache's, shared by every frame on the same photo and pinned while
     * this frame lives; they are never modified (per-frame work copies) */
    const float *photo;      /* 3 per pixel, linear */
    const float *depth;      /* 1 per pixel, metres (0, NaN, inf: unknown); NULL: none */
    const sp_kitti_label *kitti; /* the photo's KITTI labels (labels="kitti"), or NULL */
    size_t kitti_count;
    /* the photo's COCO objects with a database class (labels="coco"): the
     * array is the frame's (its visible / hidden fields are this frame's),
     * each object's category and mask the cache's */
    sp__coco_object *coco;
    size_t coco_count;
    /* film-sized (the frame's width x height: with the overscan that the
     * background's lens needs, docs/post.md#overscan) */
    double *bg_sum;          /* 3 per pixel: radiance of the samples that hit no object */
    float *fg;               /* 4 per pixel: the objects over a transparent film */
    /* the result of the last composite (post stage): the layers as they
     * were composited (after the lens, the depth occlusion and colour
     * matching) and the composite, linear, before the scene's photometric
     * <post> effects (written as _composite.exr); picture-sized (the
     * photo's width x height, the frame's out_width x out_height) */
    float *out_fg;           /* 4 per pixel */
    float *out_shadow;       /* 3 per pixel */
    float *out_rgb;          /* 3 per pixel */
    uint64_t hidden_pixels;  /* object pixels hidden by the photo's depth */
    int matched;             /* colour matching ran (a non-empty mask and ring) */
    double match_source[6], match_target[6];   /* l alpha beta mean, std: objects, photo */
    int hooked;              /* the composite hook ran */
    char *error;             /* a message for sp_frame_write (owned), or NULL */
} sp__composite;

struct sp_frame;
struct sp_diagnostics;

/* Load the background of f->desc (photo, depth map, labels) through the
 * renderer's cache (one load per file and decoding while the cache holds
 * it), every problem reported as scene:line (a label file's as file:line);
 * injects the background's distortion into the frame's post parameters (so
 * the amodal masks follow it). */
sp_status sp__composite_load(struct sp_frame *f, sp_diagnostics *diag);
void sp__composite_free(sp__composite *c);
/* (Re)allocate the composite's film for f's film size (film_alloc); the
 * picture must be the photo's size. */
sp_status sp__composite_film(struct sp_frame *f);
/* The foreground of row y (normalize of frame_render.c); inv = 1 / samples. */
void sp__composite_normalize_row(struct sp_frame *f, uint32_t y, double inv);
/* The post stage of a frame with a background (frame_post.c): fills
 * post_rgba with the composite (linear, alpha 1) and the post_* label
 * passes with the visible labels; the scene's photometric <post> effects are
 * applied by the caller afterwards. */
sp_status sp__composite_post(struct sp_frame *f);
/* The layers the composite is redone from that the raw render's EXR (the
 * frame's scene_NNNNNNNN.exr, outputs.c) holds besides its usual passes, so
 * that `synthpipe post` (frame_rendered.c) can composite again: the objects
 * over the transparent film, premultiplied RGBA, as half floats (what
 * sp__composite_post takes of them), at the film's size (the EXR's data
 * window).  The shadow ratio is the EXR's Shadow Catcher pass (float; 1
 * everywhere without a catcher), the label passes are its own; the photo,
 * its depth map and labels come from the database.  names[k] is channel k's
 * name (docs/format-outputs.md#compositing-outputs). */
#define SP__COMPOSITE_EXR_CHANNELS 4
extern const char *const sp__composite_exr_names[SP__COMPOSITE_EXR_CHANNELS];
/* The channels in sp__exr_write's terms, into out[0 .. SP__COMPOSITE_EXR_CHANNELS - 1]:
 * sp__composite_exr_names[k], half, the film's fg. */
struct sp__exr_channel;
void sp__composite_exr_channels(const struct sp_frame *f, struct sp__exr_channel *out);
/* Fill the film's fg from the EXR of a render (sp_frame_load_rendered):
 * the caller reads the channels sp__composite_exr_names into these
 * destinations (named channel k: data, stride). */
float *sp__composite_fg_channel(struct sp_frame *f, int k, size_t *stride);

/* The frame's _composite.exr (docs/format-outputs.md#compositing-outputs). */
sp_status sp__composite_write_exr(const struct sp_frame *f, const char *path, char **error);
/* The per-frame KITTI label file (docs/format-outputs.md#kitti-labels):
 * the inserted objects' labels, then the photo's own; atomic. */
sp_status sp__composite_write_kitti(const struct sp_frame *f, const char *path);
/* The per-frame JSON's "background" member (outputs.c), appended to b. */
struct sp__buf;
void sp__composite_json(const struct sp_frame *f, struct sp__buf *b);
/* The photo's KITTI objects as COCO annotations (their boxes; category by
 * class name, case-insensitive; labels without a class are left out), then
 * its COCO objects (the visible part of their masks, the file's box without
 * a mask; wholly hidden ones left out), each
 * preceded by sep when *count > 0; ids id_base * 65536 + 32768 + k (id_base
 * 0: counted on from *count). */
void sp__composite_coco(const struct sp_frame *f, uint64_t image_id, uint64_t id_base,
                        struct sp__buf *annotations, uint64_t *count, const char *sep);

#endif
