/*
 * sampler_internal.h - a scenario bound to a database (sampler*.c), and the
 * resolved scene that scene_writer.c writes as XML.
 */
#ifndef SP_SAMPLER_INTERNAL_H
#define SP_SAMPLER_INTERNAL_H

#include "dataset/scenario_internal.h"
#include "synthpipe/sampler.h"

/* A parameter as the split and variant see it. */
typedef struct sp__bound {
    const sp__param *param;
    const sp__dist *dist;          /* NUMBER, COLOR */
    const sp__selection *sel;      /* MODEL, ENVIRONMENT, MATERIAL */
    size_t *cand;                  /* MODEL, ENVIRONMENT: item indices */
    double *cdf;                   /* weights' cdf, NULL when uniform */
    size_t ncand;
} sp__bound;

/* One dummy slot of one candidate model of one object. */
typedef struct sp__slot_bind {
    size_t slot;                   /* index into the model's slots */
    size_t rule;                   /* MATERIAL param index */
    int catch_all;                 /* rule is slot="*": u is rotated */
    uint32_t rotation;             /* per-slot Cranley-Patterson shift */
    size_t *cand;                  /* material indices */
    double *cdf;
    size_t ncand;
} sp__slot_bind;

typedef struct sp__model_bind {
    sp__slot_bind *slots;
    size_t count;
} sp__model_bind;

typedef struct sp__object_bind {
    sp__model_bind *models;        /* per candidate of the model param */
    size_t count;
} sp__object_bind;

/* An <effect> as the split and variant see it: where it may go. */
typedef struct sp__effect_bind {
    int disabled;                  /* <disable effect> in the split or variant */
    unsigned char *object_ok;      /* per scenario object: passes objects= */
    unsigned char *class_ok;       /* per database class: passes classes= */
    unsigned char *material_ok;    /* per database material: materials=, tags= */
} sp__effect_bind;

struct sp_sampler {
    const sp_scenario *scenario;
    const sp_database *db;
    const sp__split *split;
    const sp__split *variant;      /* NULL: base */
    sp__bound *bound;              /* per scenario param */
    sp__object_bind *objects;
    sp__effect_bind *effects;      /* per scenario effect */
    unsigned char *post_disabled;  /* per scenario <post>: <disable post> */
    sp_diagnostics *warnings;      /* sp_sampler_warnings() */
    sp_sequence *sequence;
    uint64_t count;
    uint32_t dims;
    struct sp__place_bind *place_bind;  /* sampler_place.c */
    sp_map_reader read_map;        /* options: depth and occupancy maps */
    void *read_map_ctx;
};

typedef struct sp__value {
    double u;          /* the coordinate used */
    double value;      /* NUMBER, COLOR (palette index): the value;
                          selections: the candidate position */
    size_t item;       /* selections: database index */
} sp__value;

typedef struct sp__slot_choice {
    const sp_slot_info *slot;
    size_t material;
    int rule;          /* MATERIAL param index, -1 for fixed slots */
    double u;
    size_t position;   /* in the candidate list */
    int has_color;
    double color[3];
    const char *color_name;
    size_t *effects;   /* scenario effect indices that apply, in order */
    size_t effect_count;
} sp__slot_choice;

typedef struct sp__object_res {
    size_t model;
    double field[SP__OBJ_FIELDS];
    double matrix[16];             /* object to world, row-major */
    sp__slot_choice *slots;        /* every slot of the model, in order */
    size_t slot_count;
    uint32_t *effect_seed;         /* per scenario effect: this object's seed */
} sp__object_res;

typedef struct sp__light_res {
    double field[SP__LIGHT_FIELDS];
    int has_temperature;
    double direction[3];           /* sun: unit vector towards the sun */
} sp__light_res;

struct sp_scene {
    const sp_sampler *sampler;
    uint64_t index, point;
    double *u;                     /* dims coordinates */
    sp__value *values;             /* per scenario param */
    double cam[SP__CAM_FIELDS];
    double cam_position[3], cam_target[3], cam_up[3], cam_matrix[16];
    int has_env;
    size_t env;
    double env_field[SP__ENV_FIELDS];
    /* the scenario's <background>: the chosen database background; its
     * lighting (bg_env: the environment is the background's, bg_sun: a sun
     * light of its own) */
    int has_bg;
    size_t bg;
    int bg_env, bg_sun;
    /* the ground's material (scenario ground_material_param): database
     * index and position in the candidate list; has_ground_material 0: none */
    int has_ground_material;
    size_t ground_material, ground_position;
    sp__object_res *objects;
    sp__light_res *lights;
    double *effect_field;          /* effect_count x SP__FX_FIELDS: resolved
                                      values or the type's defaults */
    double *post_field;            /* post_count x SP__POST_MAX_FIELDS: resolved
                                      values or the fields' defaults */
    unsigned char *post_on;        /* per <post>: applied in this scene */
    struct sp__scene_place *place; /* counts, placement, framing (sampler_place.c) */
    sp__buf xml;
};

/* One binding in progress (sp_sampler_new): the sampler being built, where
 * messages go ("path:line: ..."), error and out-of-memory flags. */
typedef struct sp__binder {
    sp_sampler *s;
    sp_diagnostics *diag;
    const char *path;
    int errors;
    int oom;
} sp__binder;

#define BERR(b, line, ...)                                                    \
    do {                                                                      \
        sp__diag_addf((b)->diag, (b)->path, (line), __VA_ARGS__);             \
        (b)->errors++;                                                        \
    } while (0)

/* sampler_resolve.c: Object Info Random of an object, declared (the drawn
 * value v's fractional part) or not (a hash of the sequence point and the
 * object's position oi); both in [0, 1). */
double sp__object_random_of(double v);
double sp__object_random_hash(uint64_t point, size_t oi);

/* sampler_bind.c: with the split and variant chosen, bind every parameter
 * (overrides, filter names, palettes, model and environment candidates, the
 * dummy slots of every candidate model, effects, post); errors go to b. */
void sp__sampler_bind(sp__binder *b);

/* sampler.c: the candidate position for coordinate u (weighted by cdf, or
 * uniform over n when cdf is NULL). */
size_t sp__sampler_choose(double u, const double *cdf, size_t n);
/* sampler.c: the sequence point of sample index, and the restart model
 * position (-1 without restart). */
uint64_t sp__sampler_point_of(const sp_sampler *s, uint64_t index, long *restart_pos);
/* sampler.c: map the coordinates u to the values of every parameter except
 * materials (which depend on the chosen model). */
void sp__sampler_map_values(const sp_sampler *s, const double *u, long restart_pos,
                            sp__value *v);

/* sampler_resolve.c: the camera matrix, position and up vector from
 * scene->cam (the orbit around the target). */
void sp__scene_build_camera(sp_scene *scene);

/* scene_writer.c */
sp_status sp__scene_write(sp_scene *scene, sp__buf *out);

#endif
