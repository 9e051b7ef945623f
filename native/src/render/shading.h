/*
 * shading.h - what the path tracer knows about a surface point, and the
 * materials at it (private to native/src/render).
 *
 *   shading.c     the point's geometry (sp__surface_at) and its material:
 *                 parameters and textures (sp__material_at) or a shader
 *                 graph's closures (sp__graph_material), with effects
 *   integrator.c  the paths that use them
 */
#ifndef SP_RENDER_SHADING_H
#define SP_RENDER_SHADING_H

#include "render/render_internal.h"
#include "render/shader/closure.h"
#include "render/shader/svm.h"

/* Ray offsets: relative to the point's magnitude (integrator.c). */
#define RAY_EPS 1e-4f

typedef struct sp__hitinfo {
    sp__v3 p, ng, ns;       /* world; ng faces the side the ray came from? no: outward */
    sp__v3 dpdu, dpdv;
    sp__v3 p_obj, n_obj;    /* object space: position, shading normal (effects) */
    float uv[2];
    float bary[2];          /* the hit's barycentrics (Embree's u, v) */
    float color[4];         /* the mesh's colour attribute there (0 without) */
    uint32_t prim;
    const sp__robject *obj;
    const sp__rslot *slot;
} sp__hitinfo;

/* The ray that found a point, for the Light Path node. */
typedef struct sp__pathinfo {
    unsigned flags;          /* SP__PATH_* */
    float length;
    int depth, diffuse, glossy, transmission;
    /* the pixel footprint at the point: spread (the camera ray's
     * sp__svm_camera_spread) x distance (the path's length from the camera);
     * 0: unknown (light samples) */
    float spread, distance;
    int transparent;         /* Transparent passes (Light Path's Transparent Depth) */
} sp__pathinfo;

/* The surface's scattering: the plain Principled BSDF (b) or a graph's
 * mixture (mix).  Evaluation as sp__bsdf_eval: f without the cosine of
 * the shading frame (sf) whose local directions are passed too. */
typedef struct sp__surf {
    const sp__bsdf *b;
    const sp__mix *mix;
} sp__surf;

/* 1 when every component is finite. */
static inline int sp__finite3(sp__v3 v)
{
    return isfinite(v.x) && isfinite(v.y) && isfinite(v.z);
}

void sp__surface_at(const sp_frame *f, const sp__hit *hit, sp__hitinfo *h);
/* The camera's spread for a camera ray of direction dir (sp__pathinfo). */
float sp__camera_spread(const sp_frame *f, sp__v3 dir);
float sp__apply_effects(const sp__hitinfo *h, sp__bsdf_params *bp, sp__v3 *ns, int *mapped);
void sp__material_textured(const sp__hitinfo *h, sp__bsdf_params *bp, sp__v3 *emission,
                           sp__v3 *ns, int *mapped);
void sp__material_at(const sp__hitinfo *h, sp__bsdf_params *bp, sp__v3 *emission, sp__v3 *ns,
                     int *mapped);
int sp__graph_material(const sp_frame *f, const sp__hitinfo *h, sp__v3 wo, const sp__pathinfo *pi,
                       sp__bsdf_params *bp, sp__v3 *emission, sp__v3 *ns, int *mapped,
                       sp__mix *mix, float *holdout);

/* The summed weight of the Transparent closures of h's graph seen from wo:
 * what a shadow ray passes through there (Cycles' transparent shadows). */
sp__v3 sp__graph_transparency(const sp_frame *f, const sp__hitinfo *h, sp__v3 wo,
                              const sp__pathinfo *pi);

/* The shadow catcher's record of one camera sample (docs/renderer.md#shadow-catcher):
 * the camera ray's first hit was the catcher; the radiance the catcher
 * sends towards the camera with the objects, and without them. */
typedef struct sp__catcher_sample {
    int hit;
    sp__v3 with, without;
} sp__catcher_sample;

/* integrator.c: the alpha cut-out (an Embree filter), the camera ray through
 * film position (px, py), one path's radiance (alpha: camera-ray coverage,
 * item: the first surface's ids; cs: NULL, or for a scene with a shadow
 * catcher, filled when the camera ray's first hit is the catcher, which it
 * then passes through), the label passes of pixel (x, y). */
int sp__alpha_test(void *user, uint32_t instance, uint32_t prim, float u, float v);
void sp__camera_ray(const sp_frame *f, double px, double py, sp__v3 *org, sp__v3 *dir);
sp__v3 sp__trace_path(const sp_frame *f, sp__pixel_seeds *seeds, uint32_t index, sp__v3 org,
                      sp__v3 dir, float *alpha, uint32_t *item, sp__catcher_sample *cs);
void sp__pixel_aovs(sp_frame *f, uint32_t x, uint32_t y);

#endif
