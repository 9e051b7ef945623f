/*
 * post_types.h - what an image processing ("post") effect is, as data: its
 * kind, its numeric fields with their defaults and ranges, and its one
 * enumerated attribute (docs/post.md, docs/format-scenario.md#post).
 *
 * Shared by the data side (scenario <post>, the sampler, the scene writer)
 * and the image processing stage (post/post.h), which applies the effects
 * in the order of the kinds below.  Static tables, no ownership.
 */
#ifndef SP_POST_TYPES_H
#define SP_POST_TYPES_H

#include <stddef.h>

/* In the order the stage applies them (docs/post.md). */
typedef enum sp__post_kind {
    SP__POST_DISTORTION = 0,           /* lens distortion (geometric) */
    SP__POST_CHROMATIC_ABERRATION = 1, /* lateral CA (geometric; labels follow green) */
    SP__POST_DEFOCUS = 2,
    SP__POST_MOTION_BLUR = 3,
    SP__POST_BLUR = 4,
    SP__POST_LONGITUDINAL_CA = 5,
    SP__POST_VIGNETTING = 6,
    SP__POST_EXPOSURE = 7,
    SP__POST_NOISE = 8,
    SP__POST_HOT_PIXELS = 9,
    SP__POST_BAYER = 10,
    SP__POST_WHITE_BALANCE = 11,
    SP__POST_TONE = 12,
    SP__POST_SATURATION = 13,
    SP__POST_JPEG = 14,
    SP__POST_KIND_COUNT = 15
} sp__post_kind;

/* The most numeric fields a kind has (distortion: k1..k6, p1, p2). */
#define SP__POST_MAX_FIELDS 8

typedef struct sp__post_field {
    const char *name;      /* "iso", "read-noise", ... */
    double def;            /* its value when the scenario does not declare it */
    double lo, hi;         /* range */
    int open_lo, open_hi;  /* 1: the bound itself is excluded */
    const char *what;      /* for messages: "an ISO > 0" */
} sp__post_field;

typedef struct sp__post_type {
    const char *name;                 /* the scenario's type="..." */
    const char *attribute;            /* the enumerated attribute, or NULL:
                                         distortion "model", tone "curve" */
    const char *const *choices;       /* its values, NULL-terminated; the
                                         first is the default */
    const sp__post_field *fields;
    size_t field_count;
    int seeded;                       /* has a "seed" field whose default is
                                         derived from the scene (noise, hot
                                         pixels) */
} sp__post_type;

/* The table entry of a kind; NULL for a bad kind. */
const sp__post_type *sp__post_type_of(sp__post_kind kind);
/* "distortion", ...; NULL for a bad kind. */
const char *sp__post_kind_name(sp__post_kind kind);
/* 0 and *out for a known name, -1 otherwise. */
int sp__post_kind_parse(const char *name, sp__post_kind *out);
/* The field's index in its kind, -1 when the kind has no such field. */
int sp__post_field_index(sp__post_kind kind, const char *field);
/* The index of `value` among the attribute's choices, -1 if none. */
int sp__post_choice_index(sp__post_kind kind, const char *value);

#endif
