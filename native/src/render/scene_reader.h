/*
 * scene_reader.h - a scene description (docs/format-scene.md) read back for
 * the renderer.  Parsing is kept apart from scene building (frame.c): this
 * module only checks the file (well-formed, the scene schema, numbers) and
 * turns it into plain structs.
 *
 * Ownership: sp__scene_desc_read() fills *out; everything it points to is
 * owned by it and released by sp__scene_desc_free().  File references
 * (mesh, texture and environment files) are kept as written: relative to the
 * database folder; the renderer resolves and checks them.
 */
#ifndef SP_SCENE_READER_H
#define SP_SCENE_READER_H

#include <stddef.h>
#include <stdint.h>

#include "post/post.h"
#include "render/effects.h"
#include "synthpipe/database.h"
#include "synthpipe/scene.h"
#include "synthpipe/status.h"

/* A <set input value> of a graph slot: the value of an exposed input. */
typedef struct sp__desc_set {
    char *input;                    /* the expose's name */
    float value[4];
    int count;                      /* numbers given: 1, 3 or 4 */
    int line;
} sp__desc_set;

typedef struct sp__desc_slot {
    char *name;
    char *material;                 /* material id */
    sp_material_params params;      /* texture[].file point into owned strings;
                                       the defaults for a graph slot */
    int is_graph;                   /* the slot holds <graph> (a graph material) */
    sp__desc_set *sets;             /* its <set>s, in document order */
    size_t set_count;
    int line;                       /* of <slot>, for messages */
    sp__effect_params *effects;     /* the slot's <effect>s in document order, every
                                       attribute resolved (defaults for the missing
                                       ones) and checked; NULL when none */
    size_t effect_count;
} sp__desc_slot;

typedef struct sp__desc_object {
    char *name;
    uint32_t instance;              /* >= 1 */
    char *model;
    char *class_name;
    uint32_t class_id;
    int is_mesh;
    char *mesh_file;                /* is_mesh */
    sp_primitive primitive;         /* !is_mesh */
    float primitive_size;
    double transform[16];           /* object to world, row-major */
    double random;                  /* Object Info Random: the random attribute in [0, 1),
                                       or (none written) sp__svm_object_random(name) */
    int random_written;             /* the random attribute was given */
    sp__desc_slot *slots;
    size_t slot_count;
    int annotated;                  /* 0: annotated="false" (a distractor: no labels) */
} sp__desc_object;

/* The ground (<ground>): the square |x|, |y| <= size/2 of the plane z = 0. */
typedef enum sp__desc_ground_mode {
    SP__GROUND_NONE = 0,        /* no <ground>: no ground */
    SP__GROUND_SURFACE = 1,     /* visible to every ray */
    SP__GROUND_CATCHER = 2      /* a shadow catcher: invisible to camera rays */
} sp__desc_ground_mode;

typedef enum sp__desc_light_type { SP__DESC_SUN, SP__DESC_POINT, SP__DESC_AREA } sp__desc_light_type;

typedef struct sp__desc_light {
    char *name;
    sp__desc_light_type type;
    double color[3];
    int has_temperature;
    double temperature;             /* kelvin */
    double direction[3];            /* sun: towards the sun; area: emitting normal */
    double position[3];             /* point, area */
    double strength;                /* sun: W/m^2 */
    double angle;                   /* sun: degrees, angular diameter */
    double power;                   /* point, area: W */
    double radius;                  /* point: m */
    double size;                    /* area: m, side of the square */
} sp__desc_light;

/* The photo the objects are composited into (<background>, issue 12;
 * docs/compositing.md).  Files are relative to the database folder. */
typedef enum sp__desc_labels { SP__LABELS_NONE = 0, SP__LABELS_COCO = 1, SP__LABELS_KITTI = 2 }
    sp__desc_labels;

typedef struct sp__desc_background {
    char *id;
    char *image;                    /* the photo */
    uint32_t width, height;         /* its size, = the <image>'s */
    char *depth;                    /* depth map; NULL: none */
    double depth_scale;             /* metres per stored unit */
    char *occupancy;                /* NULL: none (placement only) */
    int has_distortion;
    double distortion[5];           /* k1 k2 p1 p2 k3 (OpenCV / Brown-Conrady) */
    sp__desc_labels labels;
    char *labels_file;              /* NULL without labels */
    char *labels_image;             /* COCO: the photo's file_name; else NULL */
    int colour_match;               /* 0 none, 1 statistics */
    int line;
} sp__desc_background;

typedef struct sp__desc_param {
    char *name;
    char *value;                    /* as written */
    uint32_t coord;
    double u;
} sp__desc_param;

typedef struct sp__scene_desc {
    char *path;                     /* the file read, for messages */
    char *scenario, *database, *split, *variant;   /* split/variant may be NULL */
    uint64_t index;
    char *sequence;
    uint64_t seed, point;
    double *vector;
    uint32_t dimensions;
    sp__desc_param *params;
    size_t param_count;
    uint32_t width, height, spp, max_bounces;
    int intrinsics;                 /* 0: perspective with fov */
    double fov;                     /* horizontal, degrees */
    double fx, fy, cx, cy, skew;
    double cam_position[3], cam_target[3], cam_up[3], cam_matrix[16];
    int has_environment;
    char *env_id, *env_file;
    double env_rotation, env_intensity;
    sp__desc_ground_mode ground_mode;
    double ground_size;             /* metres, the square's edge */
    double ground_dome;             /* catcher: the dome's radius (metres); 0: none */
    double ground_dome_height;      /* its capture point's height (metres) */
    int ground_line;
    int has_ground_slot;            /* else the default material (catcher only) */
    sp__desc_slot ground_slot;
    int has_background;
    sp__desc_background background;
    int has_placement;              /* <placement>: the record of the placement */
    sp_scene_placement_info placement;   /* failures and their strings owned */
    sp__desc_light *lights;
    size_t light_count;
    sp__desc_object *objects;
    size_t object_count;
    sp__post_params post;           /* the <post> elements; post.enabled 0: none */
    /* the same as written, per kind (for the per-frame JSON) */
    double post_field[SP__POST_KIND_COUNT][SP__POST_MAX_FIELDS];
    size_t post_field_count[SP__POST_KIND_COUNT];
    int post_choice[SP__POST_KIND_COUNT];
    /* A 64-bit hash of everything in the file that the render depends on:
     * the root's format, database and index, and every element but
     * <sample>, <parameters> and <post> (names, attributes, text with its
     * whitespace runs as one space).  Two scenes with the same key render
     * the same passes; their image processing may differ (a variant that
     * disables a <post>).  In the EXR as synthpipe/renderKey. */
    uint64_t render_key;
} sp__scene_desc;

/* Read and check the scene description at path (or in memory: data/len,
 * named `name` in messages).  Problems go to diag as file:line: message and
 * give SP_ERROR_INVALID_INPUT. */
sp_status sp__scene_desc_read(const char *path, sp_diagnostics *diag, sp__scene_desc *out);
sp_status sp__scene_desc_read_memory(const char *data, size_t len, const char *name,
                                     sp_diagnostics *diag, sp__scene_desc *out);
void sp__scene_desc_free(sp__scene_desc *desc);

#endif
