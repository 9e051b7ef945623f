/*
 * post_types.c - the table of image processing effects (post_types.h).
 * Ranges follow what the stage can do (post/blur.h: kernel radii of at most
 * 256 pixels).
 */
#include "dataset/post_types.h"

#include <math.h>
#include <string.h>

#define INF INFINITY
#define ANY -INF, INF, 0, 0

static const sp__post_field distortion[] = {
    {"k1", 0, ANY, "a coefficient"}, {"k2", 0, ANY, "a coefficient"},
    {"k3", 0, ANY, "a coefficient"}, {"k4", 0, ANY, "a coefficient"},
    {"k5", 0, ANY, "a coefficient"}, {"k6", 0, ANY, "a coefficient"},
    {"p1", 0, ANY, "a coefficient"}, {"p2", 0, ANY, "a coefficient"},
};
static const sp__post_field lateral_ca[] = {
    {"red-scale", 1, 0.5, 2, 0, 0, "a magnification in [0.5, 2]"},
    {"blue-scale", 1, 0.5, 2, 0, 0, "a magnification in [0.5, 2]"},
};
static const sp__post_field defocus[] = {
    {"focus", 5, 0, INF, 1, 0, "a focus distance > 0 (metres)"},
    {"radius", 2, 0, 256, 0, 0, "a blur radius in [0, 256] pixels"},
};
static const sp__post_field motion[] = {
    {"length", 5, 0, 500, 0, 0, "a length in [0, 500] pixels"},
    {"angle", 0, ANY, "an angle (degrees)"},
};
static const sp__post_field blur[] = {
    {"sigma", 1, 0, 85, 0, 0, "a standard deviation in [0, 85] pixels"},
};
static const sp__post_field longitudinal_ca[] = {
    {"red-sigma", 0.5, 0, 85, 0, 0, "a standard deviation in [0, 85] pixels"},
    {"green-sigma", 0, 0, 85, 0, 0, "a standard deviation in [0, 85] pixels"},
    {"blue-sigma", 0.5, 0, 85, 0, 0, "a standard deviation in [0, 85] pixels"},
};
static const sp__post_field vignetting[] = {
    {"strength", 0.3, 0, 1, 0, 0, "a strength in [0, 1]"},
    {"exponent", 2, 0, INF, 1, 0, "an exponent > 0"},
};
static const sp__post_field exposure[] = {
    {"ev", 0, -30, 30, 0, 0, "an exposure in [-30, 30] stops"},
};
static const sp__post_field noise[] = {
    {"iso", 100, 0, INF, 1, 0, "an ISO > 0"},
    {"full-well", 10000, 0, INF, 1, 0, "a full-well capacity > 0 (electrons)"},
    {"read-noise", 3, 0, INF, 0, 0, "a read noise >= 0 (electrons)"},
    {"seed", 0, 0, 4294967295.0, 0, 0, "a seed in [0, 4294967295]"},
};
static const sp__post_field hot_pixels[] = {
    {"fraction", 1e-4, 0, 1, 0, 0, "a fraction in [0, 1]"},
    {"value", 1, 0, INF, 0, 0, "a value >= 0"},
    {"seed", 0, 0, 4294967295.0, 0, 0, "a seed in [0, 4294967295]"},
};
static const sp__post_field white_balance[] = {
    {"red", 1, 0, INF, 0, 0, "a gain >= 0"},
    {"green", 1, 0, INF, 0, 0, "a gain >= 0"},
    {"blue", 1, 0, INF, 0, 0, "a gain >= 0"},
};
static const sp__post_field tone[] = {
    {"gamma", 2.2, 0, INF, 1, 0, "a gamma > 0"},
};
static const sp__post_field saturation[] = {
    {"saturation", 1, 0, INF, 0, 0, "a saturation >= 0"},
};
static const sp__post_field jpeg[] = {
    {"quality", 90, 1, 100, 0, 0, "a JPEG quality in [1, 100]"},
};

static const char *const models[] = {"brown", "fisheye", NULL};
static const char *const curves[] = {"srgb", "gamma", "linear", NULL};

#define T(n, f, s) {n, NULL, NULL, f, sizeof f / sizeof *f, s}
static const sp__post_type types[SP__POST_KIND_COUNT] = {
    {"distortion", "model", models, distortion, 8, 0},
    T("chromatic-aberration", lateral_ca, 0),
    T("defocus", defocus, 0),
    T("motion-blur", motion, 0),
    T("blur", blur, 0),
    T("longitudinal-ca", longitudinal_ca, 0),
    T("vignetting", vignetting, 0),
    T("exposure", exposure, 0),
    T("noise", noise, 1),
    T("hot-pixels", hot_pixels, 1),
    {"bayer", NULL, NULL, NULL, 0, 0},
    T("white-balance", white_balance, 0),
    {"tone", "curve", curves, tone, 1, 0},
    T("saturation", saturation, 0),
    T("jpeg", jpeg, 0),
};
#undef T

const sp__post_type *sp__post_type_of(sp__post_kind kind)
{
    return (unsigned)kind < SP__POST_KIND_COUNT ? &types[kind] : NULL;
}

const char *sp__post_kind_name(sp__post_kind kind)
{
    return (unsigned)kind < SP__POST_KIND_COUNT ? types[kind].name : NULL;
}

int sp__post_kind_parse(const char *name, sp__post_kind *out)
{
    for (int k = 0; name && k < SP__POST_KIND_COUNT; k++)
        if (strcmp(name, types[k].name) == 0) {
            *out = (sp__post_kind)k;
            return 0;
        }
    return -1;
}

int sp__post_field_index(sp__post_kind kind, const char *field)
{
    const sp__post_type *t = sp__post_type_of(kind);
    for (size_t i = 0; t && field && i < t->field_count; i++)
        if (strcmp(t->fields[i].name, field) == 0)
            return (int)i;
    return -1;
}

int sp__post_choice_index(sp__post_kind kind, const char *value)
{
    const sp__post_type *t = sp__post_type_of(kind);
    for (int i = 0; t && t->choices && value && t->choices[i]; i++)
        if (strcmp(t->choices[i], value) == 0)
            return i;
    return -1;
}
