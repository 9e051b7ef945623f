/*
 * effect_types.h - what a procedural surface effect is, as data: its type,
 * its parameters and their defaults (docs/effects.md, docs/format-scene.md).
 *
 * Shared by the data side (database acceptance, scenario <effect>, the
 * sampler and the scene writer) and the renderer, which evaluates effects
 * (render/effects.h).  Plain values, no ownership.
 */
#ifndef SP_EFFECT_TYPES_H
#define SP_EFFECT_TYPES_H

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
