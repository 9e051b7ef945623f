/*
 * scenario_internal.h - the parsed scenario, shared by the scenario*.c files
 * (parser) and the sampler (binding to a database, resolving samples).
 */
#ifndef SP_SCENARIO_INTERNAL_H
#define SP_SCENARIO_INTERNAL_H

#include "dataset/distribution.h"
#include "dataset/placement.h"
#include "dataset/post_types.h"
#include "base/internal.h"
#include "synthpipe/database.h"
#include "synthpipe/scenario.h"

typedef enum sp__param_kind {
    SP__PARAM_NUMBER = 0,   /* a number from a distribution */
    SP__PARAM_MODEL,        /* a model of the database */
    SP__PARAM_ENVIRONMENT,  /* an environment map */
    SP__PARAM_MATERIAL,     /* a material for one slot (or "*") */
    SP__PARAM_COLOR,        /* a palette color (override mode) */
    SP__PARAM_BACKGROUND    /* a background photo of the database */
} sp__param_kind;

typedef enum sp__weight_key { SP__W_ID, SP__W_CLASS, SP__W_TAG } sp__weight_key;
typedef struct sp__weight {
    sp__weight_key key;
    char *name;
    double value;
    int line;
} sp__weight;

typedef struct sp__palette_color {
    double rgb[3];
    double weight;
    char *name;   /* may be NULL */
} sp__palette_color;

/* What a selection draws from, and how (model, environment, material). */
typedef struct sp__selection {
    sp__strlist classes, tags, ids;   /* filters: an item passes when it
                                         matches every non-empty filter */
    sp__weight *weights;
    size_t weight_count;
    /* palette (materials only) */
    sp__palette_color *palette;
    size_t palette_count;
    int palette_filter;               /* mode="filter" */
    double palette_tolerance;         /* filter: max RGB distance */
} sp__selection;

typedef struct sp__param {
    char *name;          /* canonical name */
    sp__param_kind kind;
    int line;
    uint32_t coord;
    int explicit_coord;  /* coord given in the file */
    sp__dist dist;       /* NUMBER; COLOR: tabular over palette indices */
    sp__selection sel;   /* MODEL, ENVIRONMENT, MATERIAL */
    int object;          /* owning object index, -1 for none */
    char *slot;          /* MATERIAL: slot name or "*" */
    size_t color_param;  /* MATERIAL with palette override: its COLOR param */
    int has_color_param;
    int material_param;  /* COLOR: index of the MATERIAL param it colors */
    /* Instances (<object max="M">, docs/format-scenario.md#counts-and-instances):
     * every parameter of such an object exists once per instance slot; the
     * slot-1 parameter (instance 0) binds M consecutive coordinates (span),
     * slot k+1 the coordinate coord + k of its group's. */
    uint32_t span;       /* instance 0: number of slots (1 for the others) */
    uint32_t instance;   /* 0-based instance slot */
    long group;          /* instance > 0: index of the slot-1 parameter, else -1 */
} sp__param;

/* Fields of objects, the camera, lights, environment: indices into params,
 * or -1 when the scenario does not declare them (the default applies). */
enum { SP__OBJ_YAW, SP__OBJ_PITCH, SP__OBJ_ROLL, SP__OBJ_X, SP__OBJ_Y,
       SP__OBJ_Z, SP__OBJ_SCALE, SP__OBJ_RANDOM, SP__OBJ_FIELDS };
enum { SP__CAM_AZIMUTH, SP__CAM_ELEVATION, SP__CAM_DISTANCE, SP__CAM_TX,
       SP__CAM_TY, SP__CAM_TZ, SP__CAM_ROLL, SP__CAM_FOV, SP__CAM_FIELDS };
enum { SP__LIGHT_AZIMUTH, SP__LIGHT_ELEVATION, SP__LIGHT_STRENGTH,
       SP__LIGHT_ANGLE, SP__LIGHT_X, SP__LIGHT_Y, SP__LIGHT_Z,
       SP__LIGHT_POWER, SP__LIGHT_RADIUS, SP__LIGHT_SIZE,
       SP__LIGHT_TEMPERATURE, SP__LIGHT_FIELDS };
enum { SP__ENV_ROTATION, SP__ENV_INTENSITY, SP__ENV_FIELDS };
/* The numeric parameters of an <effect> (effect.NAME.FIELD).  SP__FX_ON is
 * declared by <probability value="p"/>: a tabular 1 (on, weight p) / 0 (off,
 * weight 1 - p) over its own coordinate. */
enum { SP__FX_ON, SP__FX_AMOUNT, SP__FX_SCALE, SP__FX_CONTRAST, SP__FX_SEED,
       SP__FX_COLOR_VARIATION, SP__FX_EXTENT_MIN, SP__FX_EXTENT_MAX,
       SP__FX_ANGLE, SP__FX_FIELDS };

extern const char *const sp__obj_field_names[SP__OBJ_FIELDS];
extern const double sp__obj_field_defaults[SP__OBJ_FIELDS];
extern const char *const sp__cam_field_names[SP__CAM_FIELDS];
extern const double sp__cam_field_defaults[SP__CAM_FIELDS];
extern const char *const sp__light_field_names[SP__LIGHT_FIELDS];
extern const char *const sp__env_field_names[SP__ENV_FIELDS];
extern const double sp__env_field_defaults[SP__ENV_FIELDS];
extern const char *const sp__fx_field_names[SP__FX_FIELDS];  /* "on", "amount", ... */

/* <place> in an <object> (docs/format-scenario.md#place): shared by the
 * instance slots of the object, owned by slot 1. */
typedef struct sp__place_decl {
    int line;
    int on_support;            /* <on object="..."/> instead of a region */
    sp__region region;         /* rect, disk, polygon, polyline */
    char *support_object;      /* <on object>: an earlier object's name */
    sp__strlist support_surfaces;  /* <on surface="...">: names, empty: any */
    size_t support_first;      /* resolved: first object index (slot 1) */
    double spacing;            /* metres, >= 0 */
    unsigned attempts;         /* tries per instance, >= 1 */
    int rest;                  /* lowest point on the ground or surface */
    int along;                 /* polyline: heading along the line */
    int collide_mesh;          /* collide="mesh": exact mesh tests after the boxes */
    int settle;                /* settle="true": dropped with ODE (settle.h) */
    double settle_time;        /* settle_time: seconds simulated at most */
    /* with a <background> (docs/format-scenario.md#place-on-real-geometry) */
    int geometry;              /* SP__GEOM_*: the region is real geometry */
    sp__strlist trajectories;  /* <trajectory names>: empty: all */
    double width;              /* <trajectory width>: lateral spread, metres */
    int plane_kind;            /* <plane kind>: SP__PLANE_KIND_* */
    int occupancy;             /* occupancy="true": free floor only */
    int inside;                /* inside: -1 default (true with a background) */
    int geometry_line;         /* the region element's line */
} sp__place_decl;

enum { SP__GEOM_NONE = 0, SP__GEOM_TRAJECTORY, SP__GEOM_PLANE };
enum { SP__PLANE_KIND_HORIZONTAL = 0, SP__PLANE_KIND_VERTICAL, SP__PLANE_KIND_ANY };

enum { SP__AIM_NONE = 0, SP__AIM_GROUP, SP__AIM_INSTANCE };

typedef struct sp__object {
    char *name;
    int line;
    size_t model_param;
    int field[SP__OBJ_FIELDS];
    size_t *material_params;   /* MATERIAL params of this object */
    size_t material_count;
    /* instances: an <object max="M"> is M consecutive sp__objects */
    uint32_t max;              /* M, the declared maximum (1 by default) */
    uint32_t slot;             /* 0-based instance slot */
    size_t first;              /* index of slot 0 */
    int count_param;           /* slot 0: OBJECT.count, -1: fixed_count */
    uint32_t fixed_count;      /* count="N" (default M) */
    int annotated;             /* 0: annotated="false" (a distractor) */
    sp__place_decl *place;     /* NULL: not placed; owned by slot 0 */
    int place_param[3];        /* OBJECT.place.s, .t, .plane (planes only), -1: none */
} sp__object;

typedef enum sp__light_type { SP__LIGHT_SUN, SP__LIGHT_POINT, SP__LIGHT_AREA } sp__light_type;
typedef struct sp__light {
    char *name;
    int line;
    sp__light_type type;
    double color[3];
    int field[SP__LIGHT_FIELDS];
} sp__light;

/* <effect name="N" type="T">: a procedural effect enabled on the slots that
 * pass every given filter and whose material accepts T (database rule). */
typedef struct sp__effect {
    char *name;
    int line;
    int type;                  /* sp__effect_type */
    int space;                 /* sp__effect_space */
    int has_color;
    double color[3];
    sp__strlist classes;       /* model classes */
    sp__strlist objects;       /* scenario object names */
    sp__strlist materials;     /* material ids */
    sp__strlist tags;          /* material tags */
    int field[SP__FX_FIELDS];  /* param index, -1: the type's default */
} sp__effect;

/* <post name="N" type="T">: an image processing effect (docs/post.md). */
typedef struct sp__post_decl {
    char *name;
    int line;
    int kind;                           /* sp__post_kind */
    int choice;                         /* the attribute's value (model, curve) */
    int on;                             /* post.NAME.on: param index, -1: always */
    int field[SP__POST_MAX_FIELDS];     /* param index, -1: the field's default */
} sp__post_decl;

/* <disable effect="N"/> or <disable post="N"/> in a split or variant:
 * exactly one of the names is set. */
typedef struct sp__disable {
    char *effect_name;
    char *post_name;
    int line;
    size_t effect;             /* resolved index (effect or post) */
} sp__disable;

/* A replacement of one parameter's distribution or selection, keeping its
 * coordinate (splits and variants). */
typedef struct sp__override {
    char *param_name;
    int line;
    size_t param;           /* resolved index */
    int is_dist;
    int has_palette_node;   /* the override gives a <palette> */
    sp__dist dist;
    sp__selection sel;
} sp__override;

typedef struct sp__split {
    char *name;
    int line;
    uint64_t samples;
    unsigned pools;         /* SP_POOL_* */
    uint64_t seed;
    uint64_t offset;
    sp__override *overrides;
    size_t override_count;
    sp__disable *disables;
    size_t disable_count;
    /* a variant's <ground mode="..."/>: the ground's mode (0 none, 1 surface,
     * 2 catcher) instead of the scenario's; -1: unchanged */
    int ground_mode;
    int ground_line;
} sp__split;

struct sp_scenario {
    char *path;
    char *name;
    char *description;
    uint64_t samples;
    uint64_t seed;
    sp_sequence_kind sequence;
    int restart;            /* restart per model */
    size_t restart_param;   /* the MODEL param it iterates */
    int restart_line;
    uint32_t dims;

    uint32_t width, height, spp, max_bounces;

    sp__param *params;
    size_t param_count, param_capacity;

    int camera_field[SP__CAM_FIELDS];
    /* <camera aim="group|instance"> and <framing> (docs/format-scenario.md#aim-and-framing) */
    int cam_aim;                 /* SP__AIM_* */
    char *aim_object;            /* aim="instance": the object's name */
    size_t aim_first;            /* resolved: its slot-0 object index */
    int aim_param;               /* camera.aim: which present instance, -1: none */
    int aim_line;
    int has_framing;
    int framing_line;
    int framing_inside;          /* every annotated instance inside the frame */
    double framing_visible;      /* the least visible fraction, in [0, 1] */
    unsigned framing_attempts;   /* camera tries, >= 1 */
    int has_intrinsics;
    double fx, fy, cx, cy, skew;

    int has_environment;
    size_t environment_param;
    int environment_line;

    /* <background> (docs/format-scenario.md#background): the photo, its
     * camera, ground and lighting replace the scenario's camera */
    int has_background;
    size_t background_param;
    int background_line;
    int colour_match;       /* 0 none, 1 statistics */
    int image_size_line;    /* <image> with width or height: its line, else 0 */
    int camera_line;        /* <camera>: its line, else 0 */
    int env_field[SP__ENV_FIELDS];

    /* <ground> (docs/format-scenario.md#ground): mode 0 none (also without
     * the element), 1 surface, 2 catcher; the edge of the square in metres;
     * its material rule ground.material (a MATERIAL param, object -1) */
    int ground_mode;
    int ground_line;
    double ground_size;
    int has_ground_material;
    size_t ground_material_param;
    int ground_size_param;       /* ground.size (<size> in <ground>), -1: the attribute */
    /* dome="R" dome_height="H" (catcher only): the environment projected
     * onto the ground within R of the origin, seen from (0, 0, H); 0: none */
    double ground_dome, ground_dome_height;

    sp__object *objects;
    size_t object_count;
    sp__light *lights;
    size_t light_count;
    sp__effect *effects;    /* document order: the order in every slot */
    size_t effect_count;
    sp__post_decl *posts;   /* document order (the stage's order is by kind) */
    size_t post_count;

    size_t *order_params;   /* <order by>: param indices */
    size_t order_count;
    int order_line;

    sp__split *splits;      /* at least one: an implicit split when none */
    size_t split_count;
    int implicit_split;
    sp__split *variants;    /* samples/pools/seed unused */
    size_t variant_count;
};

/* Find a param by canonical name; -1 when absent. */
long sp__scenario_find_param(const sp_scenario *s, const char *name);
void sp__selection_free(sp__selection *sel);
sp_status sp__selection_copy(sp__selection *dst, const sp__selection *src);

#endif
