/*
 * effects.h - procedural surface effects (dirt, rust, scratches, icing):
 * parameterized layers over any material, evaluated at shading time
 * (paper, section 3.3).
 *
 * This header is the contract between the data side (database, scenario,
 * sampler, scene writer: which slot gets which effect with which values)
 * and the shading side (effects.c, noise.c, render.c: what an effect does
 * to a surface point).  A scene description carries, inside each <slot>,
 * zero or more resolved effects (docs/format-scene.md):
 *
 *   <effect type="dirt" amount="0.4" scale="0.25" contrast="0.7" seed="17"
 *           color-variation="0.2" space="object" extent-min="0" extent-max="0.3"
 *           color="0.12 0.09 0.06" angle="0"/>
 *
 * and the renderer applies them in document order.
 *
 * Ownership: plain values, no pointers.
 */
#ifndef SP_EFFECTS_H
#define SP_EFFECTS_H

#include <stdint.h>

typedef enum sp__effect_type {
    SP__EFFECT_DIRT = 0,       /* darkens and roughens; gathers low and in creases */
    SP__EFFECT_RUST,           /* spotty orange-brown patches; rougher, less metallic */
    SP__EFFECT_SCRATCHES,      /* thin directional lines: roughness and shading normal */
    SP__EFFECT_ICING,          /* whitish, bumpy, on upward-facing surfaces */
    SP__EFFECT_COUNT
} sp__effect_type;

typedef enum sp__effect_space {
    SP__EFFECT_SPACE_OBJECT = 0,   /* noise follows the object (moves with it) */
    SP__EFFECT_SPACE_WORLD = 1     /* noise fixed in the world */
} sp__effect_space;

/* One resolved effect.  Ranges are those the scene schema accepts. */
typedef struct sp__effect_params {
    sp__effect_type type;
    float amount;            /* [0,1] coverage: 0 nowhere, 1 everywhere it can be */
    float scale;             /* > 0, metres: the size of the pattern's features */
    float contrast;          /* [0,1] strength / sharpness of the pattern */
    uint32_t seed;           /* decorrelates patterns: any value */
    float color_variation;   /* [0,1] variation of the deposit's color */
    sp__effect_space space;
    float extent[2];         /* [0,1], min <= max: the band of the object's height
                                (its bounding box along object z, or world z for
                                SP__EFFECT_SPACE_WORLD) the effect may cover;
                                0 1 = all of it, 0 0.3 = the lower 30% */
    float color[3];          /* linear RGB of the deposit (dirt, rust, ice);
                                scratches: the exposed color, if base is painted */
    float angle;             /* degrees: scratches' main direction about the
                                surface normal (object x = 0); others: unused */
} sp__effect_params;

/* Defaults per type (the values a scene gets for attributes it leaves out). */
void sp__effect_params_default(sp__effect_type type, sp__effect_params *out);

/* "dirt", "rust", "scratches", "icing"; NULL for a bad type. */
const char *sp__effect_type_name(sp__effect_type type);
/* Returns 0 and sets *out for a known name, -1 otherwise. */
int sp__effect_type_parse(const char *name, sp__effect_type *out);

#endif
