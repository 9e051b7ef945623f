/*
 * effect_types.c - effect names and default parameters (effect_types.h).
 */
#include "dataset/effect_types.h"

#include <string.h>

static const char *const names[SP__EFFECT_COUNT] = {"dirt", "rust", "scratches", "icing"};

const char *sp__effect_type_name(sp__effect_type type)
{
    return (unsigned)type < SP__EFFECT_COUNT ? names[type] : NULL;
}

int sp__effect_type_parse(const char *name, sp__effect_type *out)
{
    for (int k = 0; name && k < SP__EFFECT_COUNT; k++)
        if (strcmp(name, names[k]) == 0) {
            *out = (sp__effect_type)k;
            return 0;
        }
    return -1;
}

void sp__effect_params_default(sp__effect_type type, sp__effect_params *out)
{
    static const float color[SP__EFFECT_COUNT][3] = {
        {0.10f, 0.075f, 0.05f},  /* dirt: dark brown */
        {0.28f, 0.09f, 0.025f},  /* rust: orange-brown */
        {0.60f, 0.60f, 0.60f},   /* scratches: bare metal grey */
        {0.80f, 0.85f, 0.90f},   /* icing: bluish white */
    };
    memset(out, 0, sizeof *out);
    out->type = (unsigned)type < SP__EFFECT_COUNT ? type : SP__EFFECT_DIRT;
    out->amount = 0.5f;
    out->scale = type == SP__EFFECT_SCRATCHES ? 0.05f : 0.2f;
    out->contrast = 0.5f;
    out->seed = 0;
    out->color_variation = 0.2f;
    out->space = SP__EFFECT_SPACE_OBJECT;
    out->extent[0] = 0.0f;
    out->extent[1] = 1.0f;
    memcpy(out->color, color[out->type], sizeof out->color);
    out->angle = 0.0f;
}
