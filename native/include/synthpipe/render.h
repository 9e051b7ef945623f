/*
 * synthpipe/render.h - the batch path tracer, step by step.
 *
 *   sp_renderer   the device: the database, the Embree device, the resource
 *                 cache (models with their acceleration structures, textures,
 *                 environment maps) kept across frames, the thread count.
 *   sp_frame      one scene description loaded for rendering, with its film:
 *                 samples accumulate over calls to sp_frame_render(), so a
 *                 preview can refine progressively and stop at any time.
 *
 * A batch renders each frame to its sample count and writes it:
 *
 *   sp_renderer *r;  sp_renderer_new(db, &options, &r);
 *   for each scene file:
 *       sp_frame *f;  sp_frame_load(r, path, diag, &f);
 *       sp_frame_render(f, 0, NULL, NULL);      // 0: the scene's spp
 *       sp_frame_write(f, out_dir, diag);
 *       sp_frame_free(f);
 *   sp_renderer_free(r);
 *
 * Determinism: the pixels depend only on the scene, the database and the
 * number of samples taken so far, never on the thread count or on how the
 * samples were split over sp_frame_render() calls.
 *
 * Pixel layouts (sp_frame_pass): row-major, top row first, channels
 * interleaved, linear float; ids as float-exact integers (see sp_pass).
 *
 * Ownership: the renderer keeps a pointer to the database, which must
 * outlive it; a frame keeps a pointer to its renderer.  Buffers returned by
 * sp_frame_pass() belong to the frame and stay valid until the next
 * sp_frame_render() or sp_frame_free().  A renderer is used by one thread at
 * a time (it runs its own worker threads inside).
 */
#ifndef SYNTHPIPE_RENDER_H
#define SYNTHPIPE_RENDER_H

#include <stddef.h>
#include <stdint.h>

#include "synthpipe/database.h"
#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Option structs (sp_render_options, sp_frame_settings, and
 * sp_sampler_options of sampler.h) are size-tagged: struct_size is set to
 * the sizeof the caller was compiled with (the _DEFAULT initializers do it).
 * Fields are only ever appended; a program built against an older header
 * passes its smaller struct_size and the fields it does not know take their
 * defaults; a struct_size this library does not know (e.g. from a newer
 * header) is refused with SP_ERROR_INVALID_ARGUMENT.  Version 1: the
 * layouts below. */
typedef struct sp_render_options {
    size_t struct_size;      /* sizeof(sp_render_options) */
    uint32_t threads;        /* 0: one per core */
    uint64_t cache_bytes;    /* resource cache budget; 0: 2 GiB */
    /* Version 2: a shell command run on the composite of every frame with a
     * <background> (docs/compositing.md#the-composite-hook): "CMD IMAGE MASK
     * OUT" through /bin/sh; NULL: none.  Copied by sp_renderer_new. */
    const char *composite_hook;
} sp_render_options;

#define SP_RENDER_OPTIONS_DEFAULT { sizeof(sp_render_options), 0, 0, NULL }

typedef struct sp_cache_stats {
    uint64_t loads;          /* resources loaded from disk (or built) */
    uint64_t hits;           /* requests served from the cache */
    uint64_t evictions;
    uint64_t bytes_read;     /* bytes of files read */
    uint64_t bytes_held;     /* memory held now */
} sp_cache_stats;

typedef struct sp_renderer sp_renderer;
typedef struct sp_frame sp_frame;

sp_status sp_renderer_new(const sp_database *db, const sp_render_options *options,
                          sp_renderer **out);
void sp_renderer_free(sp_renderer *renderer);
void sp_renderer_cache_stats(const sp_renderer *renderer, sp_cache_stats *out);

/* Load a scene description (a file, or XML text named `name` in messages):
 * parse it, load or reuse its models, textures and environment map.
 * Problems (a bad scene file, a missing or corrupt mesh, texture or HDRI)
 * go to diag and give SP_ERROR_INVALID_INPUT. */
sp_status sp_frame_load(sp_renderer *renderer, const char *path, sp_diagnostics *diag,
                        sp_frame **out);
sp_status sp_frame_load_memory(sp_renderer *renderer, const char *xml, size_t len,
                               const char *name, sp_diagnostics *diag, sp_frame **out);
void sp_frame_free(sp_frame *frame);

/* Load a frame back from what a render wrote (`synthpipe post`,
 * docs/post.md): the scene description at scene_path and the passes of
 * exr_path, the scene_NNNNNNNN.exr that sp_frame_write() wrote for a scene
 * that differs from this one at most in its <post> (and its <parameters>
 * and <sample> records, e.g. the same sample of another variant): the EXR's
 * render key must be the scene's.  The image size is the EXR's (the
 * intrinsics scaled as sp_frame_configure() scales them), the samples its
 * count.  The frame is loaded through renderer as sp_frame_load() loads it
 * (models and acceleration structure: the instance-alone labels are traced
 * from them), then its passes are the EXR's; it is never path traced:
 * sp_frame_render() and sp_frame_configure() refuse it
 * (SP_ERROR_INVALID_ARGUMENT); the other
 * calls work as on a rendered frame, and sp_frame_write() writes exactly the
 * files a render of scene_path would have written (the EXR copied byte for
 * byte, the picture, labels and JSON through scene_path's <post>).  A
 * scene with a <background> is composited again (its photo, depth map and
 * labels loaded from the database, the objects over the transparent film
 * and the shadow ratio from the EXR; docs/compositing.md).
 * Problems (a bad scene file, a missing EXR or channel, an EXR of another
 * scene) go to diag and give SP_ERROR_INVALID_INPUT.  The frame keeps no
 * pointer to the arguments; free it with sp_frame_free(). */
sp_status sp_frame_load_rendered(sp_renderer *renderer, const char *scene_path,
                                 const char *exr_path,
                                 sp_diagnostics *diag, sp_frame **out);

typedef struct sp_frame_settings {
    size_t struct_size;      /* sizeof(sp_frame_settings) */
    uint32_t width, height;  /* 0: the scene's <image> */
    uint32_t spp;            /* 0: the scene's */
    uint32_t max_bounces;    /* 0: the scene's */
    /* Version 2: the seed of the pixel sampler's random numbers, for
     * independent renders of one scene (e.g. to estimate their noise): 0
     * the default numbers (those of every earlier version), any other value
     * other numbers, the image again a pure function of the scene and the
     * seed (whatever the thread count). */
    uint64_t seed;
} sp_frame_settings;

#define SP_FRAME_SETTINGS_DEFAULT { sizeof(sp_frame_settings), 0, 0, 0, 0, 0 }

/* Override the scene's image settings (width and height: the picture's);
 * resets the film.  Call before the first sp_frame_render(). */
sp_status sp_frame_configure(sp_frame *frame, const sp_frame_settings *settings);
/* The size of the passes (sp_frame_pass): the picture's, or larger by the
 * overscan when the lens of the scene's <post> sees beyond the pinhole
 * frame (docs/post.md#overscan; the picture then sits at the offset the
 * per-frame JSON's image.overscan gives, its size is the JSON's). */
void sp_frame_size(const sp_frame *frame, uint32_t *width, uint32_t *height);
/* The picture within the passes: its size (the scene's <image>, or
 * sp_frame_configure's width and height) and the overscan margins around it
 * (margin: left, top, right, bottom, in pixels of the passes; all 0 without
 * overscan), so that the passes are width + margin[0] + margin[2] by
 * height + margin[1] + margin[3] and the picture's pixel (x, y) is the
 * passes' (x + margin[0], y + margin[1]).  NULL arguments are skipped; a NULL
 * frame gives zeros.  The same figures as the per-frame JSON's image.width,
 * image.height and image.overscan (docs/format-outputs.md). */
void sp_frame_picture(const sp_frame *frame, uint32_t *width, uint32_t *height,
                      uint32_t margin[4]);
uint32_t sp_frame_samples(const sp_frame *frame);   /* taken so far */
uint32_t sp_frame_target_samples(const sp_frame *frame);

/* Progress: called from the calling thread between chunks of work with the
 * fraction done of this call; return nonzero to cancel (the film keeps the
 * samples of the finished passes). */
typedef int (*sp_progress_fn)(void *user, double fraction);

/* Add `samples` samples per pixel (0: up to the target count).  Returns
 * SP_OK, or SP_ERROR_CANCELLED when the callback or sp_frame_cancel() asked
 * to stop. */
sp_status sp_frame_render(sp_frame *frame, uint32_t samples, sp_progress_fn progress,
                          void *user);

/* Ask the sp_frame_render() running on `frame` to stop; callable from any
 * thread (the only call that is).  Every render thread finishes the image
 * row it is on and takes no other, so the render returns
 * SP_ERROR_CANCELLED within one row of work, not one pass.  The rows done
 * keep the interrupted pass's samples (the beauty then mixes two sample
 * counts between rows); the next sp_frame_render() first completes that
 * pass, so the pixels end up as those of an uninterrupted render.  A
 * request is used up by the pass it stops: one made while no render runs,
 * or after the last pass of a call took its last row, stops the next
 * sp_frame_render() at once (so a request is never lost). */
void sp_frame_cancel(sp_frame *frame);

typedef enum sp_pass {
    SP_PASS_BEAUTY = 0,   /* 4 channels: linear RGB radiance, A = object coverage */
    SP_PASS_DEPTH,        /* 1: camera-space distance along the view axis, metres; +inf: none */
    SP_PASS_NORMAL,       /* 3: world-space shading normal; 0 0 0: none */
    SP_PASS_ALBEDO,       /* 3: linear albedo of the first surface */
    SP_PASS_INSTANCE,     /* 1: instance id (the object's 1-based position), 0 background */
    SP_PASS_CLASS,        /* 1: class id of database.xml, 0 background */
    SP_PASS_MATERIAL,     /* 1: material id: 1 + the material's index in the database (id order) */
    SP_PASS_SHADOW_CATCHER, /* 3: the shadow catcher's light with the objects / without them
                               (docs/renderer.md#shadow-catcher); 1 1 1 where no camera sample
                               saw a catcher, and everywhere in scenes without one */
    SP_PASS_COUNT
} sp_pass;

/* The passes as rendered (before the scene's image processing, docs/post.md). */
sp_status sp_frame_pass(const sp_frame *frame, sp_pass pass, const float **pixels,
                        int *channels);

/* Write the frame's outputs into out_dir (docs/format-outputs.md):
 * scene_NNNNNNNN.exr (all passes as rendered: linear, pinhole, with the
 * overscan as a data window beyond the display window), .png
 * (8-bit sRGB picture; .jpg when the scene's <post> re-encodes it),
 * _instance.png and _class.png (16-bit ids), .json (metadata and boxes);
 * with image processing that moves pixels (lens distortion, lateral
 * chromatic aberration) also _post.exr, the label passes warped like the
 * picture.  The picture, id maps, boxes and annotations are those of the
 * processed image (docs/post.md).  Atomic. */
sp_status sp_frame_write(const sp_frame *frame, const char *out_dir, sp_diagnostics *diag);

/* The same files named NAME.exr, NAME.png, ... instead of scene_NNNNNNNN.*
 * (what `synthpipe run` writes, docs/format-dataset.md).  name is a plain
 * file name: not empty, no '/', '\' or '"', printable ASCII, at most 200
 * bytes (else SP_ERROR_INVALID_ARGUMENT).  Each file is atomic; a failure
 * can leave some of the frame's files whole and the rest missing. */
sp_status sp_frame_write_as(const sp_frame *frame, const char *out_dir, const char *name,
                            sp_diagnostics *diag);

/* The file name suffixes sp_frame_write_as() writes for this frame, in the
 * order it writes them (".exr", "_post.exr" when image processing moves
 * pixels, ".png" or ".jpg", "_instance.png", "_class.png", ".json"): the
 * count, and *suffixes set to a static array. */
size_t sp_frame_output_suffixes(const sp_frame *frame, const char *const **suffixes);

/* Per-object annotations from the instance pass: every object of the scene
 * (also those not visible: pixels 0, box 0 0 0 0), in scene order.  The box
 * is the visible bounding box in pixels: x, y of the top-left pixel, width,
 * height.  The array *out belongs to the caller, who releases it with
 * sp_object_annotations_free(); its strings belong to the frame and stay
 * valid until sp_frame_free(). */
typedef struct sp_object_annotation {
    uint32_t instance;       /* the instance id of the passes */
    uint32_t class_id;
    const char *name, *model, *class_name;
    uint32_t x, y, width, height;
    uint64_t pixels;         /* visible pixel count */
    /* The amodal labels (docs/format-outputs.md#amodal-labels): the object
     * rendered alone, camera rays through pixel centres as the instance
     * pass.  Set (amodal = 1) for annotated objects (class id >= 1) of a
     * rendered frame; otherwise amodal = 0 and the fields below are 0. */
    int amodal;
    uint64_t amodal_pixels;  /* pixels the object alone covers in the frame (>= pixels) */
    uint32_t amodal_x, amodal_y, amodal_width, amodal_height;   /* their box */
    uint64_t projection_pixels;  /* pixels it covers on the overscanned grid (the
                                    frame extended by its size on every side) */
    int projection_clipped;  /* its projection may reach beyond the overscan window */
    double occlusion;        /* 1 - pixels / amodal_pixels; NaN when amodal_pixels = 0 */
    double truncation;       /* 1 - (pinhole frame pixels) / projection_pixels;
                                NaN when projection_pixels = 0 */
    int kitti_occluded;      /* 0 fully visible, 1 partly, 2 largely occluded, 3 unknown */
    double kitti_truncated;  /* truncation, 1 when projection_pixels = 0 */
    /* 0 for a distractor the scene marks annotated="false": its pixels are
     * counted here, but COCO leaves it out and it has no amodal labels */
    int annotated;
} sp_object_annotation;

sp_status sp_frame_annotations(const sp_frame *frame, sp_object_annotation **out,
                               size_t *count);
/* Release an array from sp_frame_annotations(); NULL is allowed. */
void sp_object_annotations_free(sp_object_annotation *annotations);

/* A COCO-style "instances" file for a batch of frames: images, one
 * annotation per visible object (bbox, area = pixel count, segmentation as
 * uncompressed RLE of the instance mask), categories = the database's
 * classes. */
typedef struct sp_coco sp_coco;
sp_status sp_coco_new(const sp_database *db, sp_coco **out);
void sp_coco_free(sp_coco *coco);
/* Add a rendered frame; image_file is the beauty image's file name. */
/* image_file: the file_name of the image entry; NULL names the picture that
 * sp_frame_write() writes (scene_NNNNNNNN.png, or .jpg when the scene's
 * <post> re-encodes it as JPEG). */
sp_status sp_coco_add(sp_coco *coco, const sp_frame *frame, const char *image_file);
/* Write the JSON file (atomically). */
sp_status sp_coco_write(const sp_coco *coco, const char *path);

/* The COCO instances file of one frame (docs/format-dataset.md "COCO
 * files"), written atomically to path: the image with id image_id
 * (1 <= image_id <= 2^47) and file name image_file, an annotation per visible
 * object with id image_id * 65536 + instance (SP_ERROR_OUT_OF_RANGE for an
 * instance above 65535), the renderer's database's classes.  One entry per
 * line, for sp_coco_join(). */
sp_status sp_coco_write_image(const sp_frame *frame, const char *image_file, uint64_t image_id,
                              const char *path);
/* Join count files written by sp_coco_write_image() into one COCO file at
 * path, in the given order, ids kept; categories those of the first file
 * (none when count is 0).  Streams: memory does not grow with count.
 * Atomic.  SP_ERROR_IO (errno set) when a file cannot be read or path
 * written, SP_ERROR_INVALID_INPUT when a file is not one
 * sp_coco_write_image() wrote; *failed_file (may be NULL) then names it
 * (a pointer into image_files). */
sp_status sp_coco_join(const char *const *image_files, size_t count, const char *path,
                       const char **failed_file);

#ifdef __cplusplus
}
#endif
#endif
