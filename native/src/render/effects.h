/*
 * effects.h - procedural surface effects (dirt, rust, scratches, icing):
 * parameterized layers over any material, evaluated at shading time
 * (paper, section 3.3).
 *
 * What an effect is as data (type, parameters, defaults) is in
 * dataset/effect_types.h, shared with the data side (database, scenario,
 * sampler, scene writer: which slot gets which effect with which values);
 * this header is the shading side (effects.c, noise.c, shading.c: what an
 * effect does to a surface point).  A scene description carries, inside each <slot>,
 * zero or more resolved effects (docs/format-scene.md):
 *
 *   <effect type="dirt" amount="0.4" scale="0.25" contrast="0.7" seed="17"
 *           color-variation="0.2" space="object" extent-min="0" extent-max="0.3"
 *           color="0.12 0.09 0.06" angle="0"/>
 *
 * and the renderer applies them in document order.
 *
 * Evaluation (effects.c, docs/effects.md): at a surface point, each effect
 * computes a coverage mask in [0,1] from seeded noise (noise.h), the point's
 * height in the object's bounding box and the surface orientation, and
 * blends its deposit into the material parameters (and, for scratches and
 * icing, tilts the shading normal).  A mask of 0 leaves every parameter bit
 * for bit as it was.  Everything is a pure function of the hit and the
 * parameters: deterministic, no sample dimensions, no state.
 *
 * Ownership: plain values; sp__effect_hit borrows its transforms.
 */
#ifndef SP_EFFECTS_H
#define SP_EFFECTS_H

#include <stddef.h>
#include <stdint.h>

#include "dataset/effect_types.h"
#include "render/bsdf.h"
#include "render/vecmath.h"

/* --- evaluation ---------------------------------------------------------- */

/* The shading point an effect sees.  Normals are unit length. */
typedef struct sp__effect_hit {
    sp__v3 p_object;          /* position, object space (metres of the model) */
    sp__v3 p_world;           /* position, world space (Z up) */
    sp__v3 n_object;          /* interpolated shading normal, object space */
    sp__v3 ng_world;          /* geometric normal, world space */
    sp__v3 ns_world;          /* shading normal (textures applied), world space */
    float height_object;      /* [0,1]: (p_object.z - box z min) / box z extent,
                                 box = the mesh's bounding box in object space */
    float height_world;       /* [0,1]: the same in world z over the object's
                                 world-space bounding box */
    float uv[2];              /* texture coordinates (unused: effects are solid
                                 textures and need no UV layout) */
    const sp__xform *to_world;    /* object to world */
    const sp__xform *to_object;   /* world to object */
} sp__effect_hit;

/* The height fraction of z in [zmin, zmax], clamped to [0,1]; 0 for an
 * empty or degenerate range (a flat object is all "bottom"). */
float sp__effect_height(float z, float zmin, float zmax);

/*
 * sp__effect_mask - the effect's coverage at the hit for a surface with the
 * material bp (rust reads bp->metallic), in [0,1].  0 wherever the point is
 * outside the effect's extent band; nondecreasing in e->amount pointwise
 * (all other parameters fixed): 0 everywhere at amount 0.
 */
float sp__effect_mask(const sp__effect_params *e, const sp__effect_hit *h,
                      const sp__bsdf_params *bp);

/*
 * sp__effect_apply - blend the effect into bp and the shading normal *ns
 * (world space, unit; scratches and icing tilt it, and then set
 * *normal_changed to 1).  Returns the mask; with a mask of 0 nothing is
 * changed.
 */
float sp__effect_apply(const sp__effect_params *e, const sp__effect_hit *h,
                       sp__bsdf_params *bp, sp__v3 *ns, int *normal_changed);

/*
 * sp__effects_apply - every effect of a slot, in order (each sees the
 * material the previous ones left; the hit's ns_world stays the shading
 * normal before effects).  Returns the combined coverage 1 - prod(1 - m_i):
 * 0 exactly when no effect changed anything.
 */
float sp__effects_apply(const sp__effect_params *effects, size_t count, const sp__effect_hit *h,
                        sp__bsdf_params *bp, sp__v3 *ns, int *normal_changed);

#endif
