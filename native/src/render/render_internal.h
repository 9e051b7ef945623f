/*
 * render_internal.h - the renderer's frame state, shared by the render .c
 * files (renderer, frame, resources, lights, shading, integrator, workers)
 * and io/outputs.c (EXR, PNG, annotations).
 */
#ifndef SP_RENDER_INTERNAL_H
#define SP_RENDER_INTERNAL_H

#include <stdatomic.h>

#include "render/accel.h"
#include "render/amodal.h"
#include "render/bsdf.h"
#include "render/cache.h"
#include "render/composite.h"
#include "render/distribution2d.h"
#include "render/effects.h"
#include "render/envmap.h"
#include "render/mesh.h"
#include "render/pixel_sampler.h"
#include "render/scene_reader.h"
#include "render/shader/compile.h"
#include "synthpipe/render.h"
#include "render/texture.h"
#include "render/vecmath.h"

struct sp_renderer {
    const sp_database *db;
    sp__accel_device *device;
    sp__cache *cache;
    uint64_t cache_budget; /* bytes: no single resource may need more */
    uint32_t threads;
    /* shader-graph materials, compiled once per renderer when a frame first
     * uses them (index: the database's material index; NULL: not yet) */
    sp__program **programs;
    unsigned char *program_failed;
    char *composite_hook;    /* sp_render_options.composite_hook (owned), or NULL */
};

/* Cached values. */
typedef struct sp__model_res {
    sp__mesh mesh;
    sp__blas *blas;
} sp__model_res;

typedef struct sp__env_res {
    sp__texture texture;
    sp__envmap *envmap;
} sp__env_res;

typedef struct sp__rslot {
    sp_material_params params;
    const sp__texture *texture[SP_PARAM_COUNT];   /* NULL: constant */
    uint32_t material_id;                         /* 1 + database index */
    int has_alpha;                                /* alpha < 1 or an alpha texture */
    const sp__effect_params *effects;             /* into the frame's desc; applied
                                                     after textures, in order */
    size_t effect_count;
    uint32_t crypto_item;                         /* 1-based, unique in the frame:
                                                     objects in order, their slots
                                                     in order (Cryptomatte) */
    /* a shader-graph material (prog != NULL): its program (the renderer's),
     * graph (the database's), the constants with the slot's <set> values
     * and its images (owned arrays) */
    const sp__program *prog;
    const sp__graph *graph;
    float *consts;
    const sp__texture **images;
} sp__rslot;

typedef struct sp__robject {
    const sp__model_res *model;
    sp__xform to_world, to_object;
    sp__rslot *slots;
    size_t slot_count;
    uint32_t instance, class_id;
    float world_zmin, world_zmax;  /* world z range of the model's box (effects) */
    float random;                  /* Object Info Random (graph materials) */
} sp__robject;

typedef struct sp__rlight {
    sp__desc_light_type type;
    sp__v3 color;            /* color x blackbody(temperature) */
    sp__v3 direction;        /* sun: towards the sun; area: emitting normal */
    sp__v3 position;
    float cos_half_angle;    /* sun: cone of the sun disc */
    float tan_half_angle;    /* sun: radius of its disc one unit away */
    float inv_disc_area;     /* sun: 1 / (pi tan^2(half angle)); point: 1 / (pi radius^2) */
    float strength;          /* sun: irradiance W/m^2 */
    float intensity;         /* point: W/sr */
    float radius;            /* point: Cycles' sphere radius (0: a true point) */
    float radiance;          /* area: emitted radiance per unit color */
    float half_size;         /* area */
    sp__frame frame;         /* area: its plane */
} sp__rlight;

/* Cryptomatte coverage (outputs.c): per pixel, the camera samples whose first
 * hit was on each (object, slot) item, the first SP__CRYPTO_ENTRIES distinct
 * items in sample order; samples of further items are not counted. */
#define SP__CRYPTO_ENTRIES 8
typedef struct sp__crypto_entry {
    uint32_t item;           /* sp__rslot.crypto_item; 0: unused */
    uint32_t count;          /* samples */
} sp__crypto_entry;

struct sp_frame {
    sp_renderer *renderer;
    sp__scene_desc desc;
    char **pins;             /* cache keys this frame holds */
    size_t pin_count;
    sp__robject *objects;
    size_t object_count;
    sp__tlas *tlas;
    const sp__env_res *env;  /* NULL: black world */
    float env_rotation, env_intensity;
    sp__envmap_rotation env_rot; /* env_rotation's cosine and sine */
    sp__rlight *lights;
    size_t light_count;
    size_t point_disc_count; /* point lights with a radius (integrator.c point_discs) */
    size_t area_count;       /* area lights of radiance > 0 (integrator.c area_lights) */
    /* the ground (desc.ground_mode, docs/renderer.md#ground): objects[object_count]
     * is its object (instance and class 0, no Cryptomatte item) and TLAS
     * instance object_count; its square and BLAS, and its slot, are the frame's */
    sp__desc_ground_mode ground_mode;
    /* a catcher's dome (docs/renderer.md#the-dome-projection): camera rays
     * that meet it within dome_radius of the origin see the environment
     * from (0, 0, dome_height); dome_radius 0: none */
    float dome_radius, dome_height;
    sp__model_res ground_model;
    sp__rslot ground_slot;
    /* emitting triangles, light-sampled: one entry per triangle of every
     * object with an emitting slot (weight: world area x the slot's
     * emission luminance; 0 for the triangles of other slots) */
    size_t emit_count;       /* entries; 0: nothing emits */
    sp__distribution1d emit_dist;
    uint32_t *emit_object;   /* per entry: the object */
    float *emit_area;        /* per entry: the triangle's world-space area */
    size_t *emit_base;       /* per object: its first entry, SIZE_MAX: none */
    /* Cycles 3.4's light selection (sp__frame_light_picks), for the MIS
     * weights: the probability with which it picks each lamp (sun, point,
     * area light, the environment), and its density per unit area of
     * picking a point of the emitting triangles (pick probability of the
     * triangle group / their total area); 0: no such light */
    float pick_lamp;
    float pick_emitter_area;
    /* some slot's graph has a Transparent closure (or Principled alpha):
     * shadow rays pass through such surfaces (integrator.c) */
    int transparent_shadows;
    /* camera: fx .. skew are the output image's K */
    sp__xform cam_to_world, world_to_cam;
    double fx, fy, cx, cy, skew;
    /* settings: width x height is the film (every pass, the EXR's data
     * window); the output image (picture, labels, the EXR's display window)
     * is out_width x out_height, film pixel (x, y) being its pixel
     * (x - os_left, y - os_top).  They differ with overscan (frame.c,
     * docs/post.md#overscan): the lens of the scene's <post> sees beyond
     * the pinhole frame. */
    uint32_t width, height, target_spp, max_bounces;
    uint32_t out_width, out_height, os_left, os_top;
    uint32_t samples;        /* taken so far (by every pixel) */
    /* a pass interrupted by sp_frame_cancel(): rows 0 .. pending_rows - 1
     * hold its pending_count samples too; the next render completes it */
    int pending;
    uint32_t pending_rows, pending_count;
    atomic_int cancel;       /* sp_frame_cancel(), from any thread */
    sp__pixel_sampler sampler;
    /* film */
    double *sum;             /* 4 per pixel */
    float *beauty;           /* 4 per pixel: sum / samples */
    float *depth, *normal, *albedo, *instance, *class_id, *material;
    sp__crypto_entry *crypto; /* SP__CRYPTO_ENTRIES per pixel, same samples as sum */
    /* shadow catcher (ground_mode CATCHER; else NULL): 9 per pixel, sums over
     * the camera samples whose first hit was the catcher of its radiance
     * towards the camera with the objects (RGB), without them (RGB), and of
     * what the camera sees through it (RGB) */
    double *catcher_sum;
    float *shadow;           /* 3 per pixel: the Shadow Catcher pass, with / without
                                (1 where no sample saw the catcher) */
    int aovs_done;
    /* the image processing stage (frame_post.c): the picture (the beauty as
     * the EXR stores it, through the scene's <post> when it has one) and the
     * label passes that follow it (NULL unless post_geometric or the film
     * has an overscan: then the outputs' size, else the outputs
     * use the passes above) */
    float *post_rgba;        /* 4 per pixel; display values when post_display */
    int post_display;        /* a tone curve ran (else linear) */
    int post_geometric;      /* pixels moved: the labels below differ */
    float *post_depth, *post_normal, *post_albedo;
    float *post_ids[3];      /* instance, class, material */
    /* the instance-alone labels (amodal.h): one per object, NULL until the
     * first complete render of the film */
    sp__amodal *amodal;
    int post_done;           /* the fields above hold the stage's result for
                                the film as it is (0: computed when needed) */
    /* a frame of sp_frame_load_rendered (frame_rendered.c): the EXR its
     * passes come from, copied by sp_frame_write; NULL for a rendered frame */
    char *source_exr;
    /* the scene's <background> (composite.h): the photo and the composite's
     * layers; NULL without one */
    sp__composite *composite;
};

/* The EXR attributes that tie a rendered EXR to its scene (frame_rendered.c,
 * written by outputs.c): the scene's render key (sp__scene_desc.render_key,
 * 16 hex digits) and the samples per pixel taken. */
extern const char sp__exr_attr_render_key[];
extern const char sp__exr_attr_samples[];
/* With overscan (outputs.c, frame_rendered.c): "LEFT TOP RIGHT BOTTOM", the
 * margins of the data window around the display window. */
extern const char sp__exr_attr_overscan[];

/* frame_resources.c: the frame's models, textures and environment through
 * the renderer's cache (pinned for the frame's lifetime); NULL with *st set
 * and a message in diag on failure. */
const sp__model_res *sp__frame_load_model(sp_frame *f, const sp__desc_object *o,
                                          sp_diagnostics *diag, sp_status *st);
const sp__texture *sp__frame_load_texture(sp_frame *f, const sp_texture_ref *ref,
                                          sp_diagnostics *diag, sp_status *st);
const sp__env_res *sp__frame_load_env(sp_frame *f, sp_diagnostics *diag, sp_status *st);
/* Compute the Pointiness / Random Per Island of object o's model m (loaded
 * by sp__frame_load_model for this frame) unless it has them, and count them
 * in its cache entry (sp__cache_resize: the budget then evicts what it must).
 * Call while setting up a frame, before any render thread reads the model. */
sp_status sp__frame_model_topology(sp_frame *f, const sp__desc_object *o,
                                   const sp__model_res *m);
/* The same for the UV map's MikkTSpace tangents (sp__mesh_tangents): only
 * for models a material of the frame reads them on (sp__rslot_needs_tangents);
 * nothing for a mesh without UVs. */
sp_status sp__frame_model_tangents(sp_frame *f, const sp__desc_object *o,
                                   const sp__model_res *m);
/* Does the slot's material read the MikkTSpace tangents: a parameter
 * material's normal map (a normal texture with strength > 0), a graph that
 * reads them (sp__program.uses_tangent)? */
int sp__rslot_needs_tangents(const sp__rslot *rs);
/* A value the renderer's cache handed out pinned (sp__cache_get or _put
 * under key) becomes the frame's: its pin is released by sp_frame_free.
 * Returns value; NULL with *st = SP_ERROR_OUT_OF_MEMORY (the pin given
 * back) when it cannot be recorded.  For the other resources of a frame
 * (composite.c: the background's photo, depth map and labels). */
void *sp__frame_keep(sp_frame *f, const char *key, void *value, sp_status *st);
/* lights.c: the scene's lights in render form; the emitter entries (every
 * triangle of each object with an emitting slot) for next-event estimation. */
void sp__frame_build_lights(sp_frame *f);
sp_status sp__frame_build_emitters(sp_frame *f);
/* lights.c: a point light l of radius > 0 as Cycles 3.4's disc facing the
 * point it is seen from (lights.c explains).  _sample: a uniform point of
 * the disc l shows to p from (u1, u2) in [0, 1)^2, as *dir (unit, from p),
 * *dist and *pdf, its solid-angle density; returns 0 (outputs undefined)
 * when p is the light's centre.  _pdf: that density for the direction dir
 * (unit) from p that meets the disc at distance t; 0 when it cannot.
 * _hit: does the ray from org along dir (unit) meet the disc l shows to
 * org before tmax (*t its distance)? */
int sp__point_disc_sample(const sp__rlight *l, sp__v3 p, float u1, float u2, sp__v3 *dir,
                          float *dist, float *pdf);
float sp__point_disc_pdf(const sp__rlight *l, sp__v3 p, sp__v3 dir, float t);
int sp__point_disc_hit(const sp__rlight *l, sp__v3 org, sp__v3 dir, float tmax, float *t);
/* Sets f->pick_lamp and f->pick_emitter_area from the frame's lights,
 * environment and emitter entries (after the two above). */
void sp__frame_light_picks(sp_frame *f);

/* frame_post.c: run the scene's image processing on the frame's film; frees
 * any earlier result.  Run when the frame is written (sp_frame_write,
 * sp_frame_annotations, sp_coco_add: sp__frame_post_ensure), not per
 * progressive pass: sp_frame_render() drops the result (_free). */
sp_status sp__frame_post(sp_frame *frame);
void sp__frame_post_free(sp_frame *frame);
/* sp__frame_post unless its result is current (the frame's post fields are
 * a cache: filled in on a frame seen as const). */
sp_status sp__frame_post_ensure(const sp_frame *frame);
/* A beauty value as the picture sees it: rounded to a half float as the
 * EXR stores it, +-inf taken as +-65504 (frame_post.c). */
float sp__frame_picture_value(float v);
/* The instance / class / material pass the labels come from: processed
 * when the scene's post moved pixels, else the rendered one. */
const float *sp__frame_label_pass(const sp_frame *frame, int which);

/* The combined coverage (sp__effects_apply) of the surface effects at the
 * first hit of the camera ray through pixel position (px, py) (pixel units,
 * (0,0) the top-left corner of the film: the image's unless it has an
 * overscan); 0 when the ray misses or the slot
 * has none.  For tests and docs: which pixels an effect can touch. */
float sp__frame_effect_coverage(const sp_frame *f, double px, double py);

/* frame.c: the film's margins around the output image (left, top, right,
 * bottom) and its reallocation at that size (the samples are dropped);
 * SP_ERROR_OUT_OF_MEMORY also when the estimate below exceeds the
 * machine's memory. */
sp_status sp__frame_set_overscan(sp_frame *frame, const uint32_t margin[4]);
/* The margins the scene's <post> needs for the frame's output size and K. */
void sp__frame_needed_overscan(const sp_frame *frame, uint32_t margin[4]);
/* The up-front memory estimate of a frame of that film and output size:
 * at least every byte the frame allocates for its film, the image
 * processing, the instance-alone labels and the outputs (not its models,
 * textures and acceleration structures, counted by the cache). */
uint64_t sp__frame_memory_estimate(const sp__scene_desc *desc, uint32_t film_width,
                                   uint32_t film_height, uint32_t out_width,
                                   uint32_t out_height);
/* The channels of the raw EXR (sp__frame_write) of a frame of that scene:
 * the passes, Cryptomatte, a catcher's Shadow Catcher pass and a
 * composite's ViewLayer.Objects layer (the estimate's writer block). */
uint32_t sp__frame_exr_channel_count(const sp__scene_desc *desc);

/* outputs.c */
sp_status sp__frame_write_outputs(const sp_frame *frame, const char *out_dir,
                                  sp_diagnostics *diag);

#endif
