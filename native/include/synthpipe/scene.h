/*
 * synthpipe/scene.h - scene descriptions read back: what `synthpipe sample`
 * wrote (docs/format-scene.md, schema docs/schemas/scene.rng), as the
 * renderer sees it.
 *
 * sp_scene_desc_read() checks the file (well-formed, the scene schema, every
 * number) and holds its content: the header (scenario, split, sample index,
 * sequence point and vector), the resolved parameters, the image settings,
 * the camera, the environment, the ground, the lights and the objects with their
 * material slots and procedural effects.  Nothing is resolved against a
 * database: ids and file names are as written (files relative to the
 * database folder; the renderer checks them when it loads the scene).
 *
 * The info structs are returned by pointer and never allocated by the
 * caller, so later versions may append fields to them.
 *
 * Ownership: a description is created by sp_scene_desc_read() or
 * sp_scene_desc_read_memory() and released by sp_scene_desc_free(); every
 * struct, array and string it returns belongs to it and stays valid and
 * unchanged until then.  It is immutable and may be read by several threads
 * at once.
 */
#ifndef SYNTHPIPE_SCENE_H
#define SYNTHPIPE_SCENE_H

#include <stddef.h>
#include <stdint.h>

#include "synthpipe/database.h"
#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sp_scene_desc sp_scene_desc;

/* Read and check the scene description at path.  Problems go to diag (which
 * may not be NULL) as file:line: message and give SP_ERROR_INVALID_INPUT;
 * on any failure *out is NULL. */
sp_status sp_scene_desc_read(const char *path, sp_diagnostics *diag, sp_scene_desc **out);
/* The same for a document in memory (e.g. sp_scene_xml() of sampler.h);
 * name is the file name used in messages. */
sp_status sp_scene_desc_read_memory(const char *data, size_t len, const char *name,
                                    sp_diagnostics *diag, sp_scene_desc **out);
void sp_scene_desc_free(sp_scene_desc *desc);   /* NULL is allowed */

/* The header and image settings. */
typedef struct sp_scene_desc_info {
    const char *path;              /* the file (or name) read */
    const char *scenario;          /* the scenario's name */
    const char *database;          /* the database's name */
    const char *split;             /* NULL: no split */
    const char *variant;           /* NULL: the base scenario */
    uint64_t index;                /* the sample index */
    const char *sequence;          /* "sobol", "sobol-owen", "random" */
    uint64_t seed;
    uint64_t point;                /* the sequence point the sample used */
    const double *vector;          /* the sample vector, dimensions values in [0,1) */
    uint32_t dimensions;
    uint32_t width, height;        /* pixels */
    uint32_t spp;                  /* samples per pixel */
    uint32_t max_bounces;
} sp_scene_desc_info;

const sp_scene_desc_info *sp_scene_desc_header(const sp_scene_desc *desc);

/* The resolved scenario parameters, in document order. */
typedef struct sp_scene_param_info {
    const char *name;              /* canonical name, "camera.azimuth", ... */
    const char *value;             /* as written */
    const double *numbers;         /* value read as numbers (C locale), NULL when it
                                      is not a list of 1 to 16 numbers (an id) */
    size_t number_count;
    uint32_t coordinate;           /* the bound coordinate of the vector */
    double u;                      /* the coordinate's value */
} sp_scene_param_info;

size_t sp_scene_desc_param_count(const sp_scene_desc *desc);
const sp_scene_param_info *sp_scene_desc_param(const sp_scene_desc *desc, size_t i);

/* The camera: a pinhole looking from position to target, up; either a
 * horizontal field of view or OpenCV-style intrinsics in pixels. */
typedef struct sp_scene_camera_info {
    int intrinsics;                /* 0: fov; 1: fx fy cx cy skew */
    double fov;                    /* horizontal, degrees */
    double fx, fy, cx, cy, skew;
    double position[3], target[3], up[3];
    double matrix[16];             /* camera to world, row-major */
} sp_scene_camera_info;

const sp_scene_camera_info *sp_scene_desc_camera(const sp_scene_desc *desc);

typedef struct sp_scene_environment_info {
    const char *id;
    const char *file;              /* relative to the database folder */
    double rotation;               /* degrees about world z */
    double intensity;
} sp_scene_environment_info;

/* NULL when the scene has no environment. */
const sp_scene_environment_info *sp_scene_desc_environment(const sp_scene_desc *desc);

typedef enum sp_light_type {
    SP_LIGHT_SUN = 0,
    SP_LIGHT_POINT = 1,
    SP_LIGHT_AREA = 2
} sp_light_type;

typedef struct sp_scene_light_info {
    const char *name;
    sp_light_type type;
    const char *type_name;         /* "sun", "point", "area" */
    double color[3];               /* linear RGB */
    int has_temperature;
    double temperature;            /* kelvin, when has_temperature */
    double direction[3];           /* sun: towards the sun; area: emitting normal */
    double position[3];            /* point, area */
    double strength;               /* sun: W/m^2 */
    double angle;                  /* sun: angular diameter, degrees */
    double power;                  /* point, area: W */
    double radius;                 /* point: m */
    double size;                   /* area: side of the square, m */
} sp_scene_light_info;

size_t sp_scene_desc_light_count(const sp_scene_desc *desc);
const sp_scene_light_info *sp_scene_desc_light(const sp_scene_desc *desc, size_t i);

/* A procedural surface effect of a slot (docs/effects.md), every value
 * resolved (the defaults for the attributes the file leaves out). */
typedef struct sp_scene_effect_info {
    unsigned type;                 /* one SP_EFFECT_* bit of database.h */
    const char *type_name;         /* "dirt", "rust", "scratches", "icing" */
    double amount, scale, contrast;
    uint32_t seed;
    double color_variation;
    int world_space;               /* 0: the noise follows the object; 1: the world */
    double extent[2];              /* the height band it may cover, [0,1] */
    double color[3];
    double angle;                  /* scratches: degrees about the normal */
} sp_scene_effect_info;

typedef struct sp_scene_slot_info {
    const char *name;
    const char *material;          /* material id */
    const sp_material_params *params;  /* the material as written in the scene
                                          (texture files relative to the database) */
    size_t effect_count;
} sp_scene_slot_info;

typedef struct sp_scene_object_info {
    const char *name;
    uint32_t instance;             /* >= 1: the instance id of the passes */
    const char *model;             /* model id */
    const char *class_name;
    uint32_t class_id;
    sp_geometry_kind geometry;
    const char *mesh_file;         /* SP_GEOMETRY_MESH: relative to the database */
    sp_primitive primitive;        /* SP_GEOMETRY_PRIMITIVE */
    const char *primitive_name;    /* "plane", "cube", "sphere", "cylinder"; NULL for a mesh */
    double primitive_size;
    double transform[16];          /* object to world, row-major */
    size_t slot_count;
    /* Object Info Random of the instance, in [0, 1): the object's random
     * attribute (docs/format-scene.md); a scene written without one gives
     * Cycles' value for an object of this name (random_written 0) */
    double random;
    int random_written;
    int annotated;                 /* 0: annotated="false" (a distractor: no labels) */
} sp_scene_object_info;

/* The ground (<ground>, docs/format-scene.md#ground): the square
 * |x|, |y| <= size/2 of the plane z = 0, facing +Z. */
typedef enum sp_ground_mode {
    SP_GROUND_NONE = 0,            /* no ground (sp_scene_desc_ground() gives NULL) */
    SP_GROUND_SURFACE = 1,         /* a visible surface */
    SP_GROUND_CATCHER = 2          /* a shadow catcher: invisible to camera rays */
} sp_ground_mode;

typedef struct sp_scene_ground_info {
    sp_ground_mode mode;
    const char *mode_name;         /* "surface", "catcher" */
    double size;                   /* metres, the edge of the square */
    const sp_scene_slot_info *slot;  /* its material (slot name "ground");
                                        NULL: a catcher with the default material */
    /* a catcher's dome projection (docs/renderer.md#the-dome-projection):
     * the environment seen from (0, 0, dome_height) shown on the ground
     * within dome_radius of the origin; both 0: none */
    double dome_radius, dome_height;
} sp_scene_ground_info;

/* NULL when the scene has no ground.  Owned by desc, like every struct here. */
const sp_scene_ground_info *sp_scene_desc_ground(const sp_scene_desc *desc);

/* The photo the objects are composited into (<background>,
 * docs/format-scene.md#background, docs/compositing.md).  Files are as
 * written: relative to the database folder (the renderer confines them to
 * it, like mesh files); NULL for an attribute the scene leaves out. */
typedef enum sp_background_colour_match {
    SP_COLOUR_MATCH_NONE = 0,
    SP_COLOUR_MATCH_STATISTICS = 1  /* mean / std transfer inside the mask */
} sp_background_colour_match;

typedef struct sp_scene_background_info {
    const char *id;                /* the database background's id */
    const char *image;             /* the photo */
    uint32_t width, height;        /* its size: the scene's image size */
    const char *depth;             /* its depth map, or NULL */
    double depth_scale;            /* metres per stored depth unit (1 when not written) */
    const char *occupancy;         /* its free-floor mask, or NULL */
    int has_distortion;
    double distortion[5];          /* k1 k2 p1 p2 k3, when has_distortion */
    sp_background_labels labels;   /* the photo's own labels (database.h) */
    const char *labels_file;       /* NULL without labels */
    const char *labels_image;      /* COCO: the photo's file_name in it; else NULL */
    sp_background_colour_match colour_match;
} sp_scene_background_info;

/* NULL when the scene has no <background>.  Owned by desc, like every
 * struct here. */
const sp_scene_background_info *sp_scene_desc_background(const sp_scene_desc *desc);

/* The placement record (<placement>, docs/format-scene.md#placement): the
 * present instances with a <place>, how many were placed, and one entry per
 * instance that was not. */
typedef struct sp_scene_placement_failure {
    const char *object;            /* the object's name */
    uint32_t instance;             /* its instance id */
    const char *reason;            /* "overlap", "no-support" */
    uint32_t attempts;
} sp_scene_placement_failure;

typedef struct sp_scene_placement_info {
    uint32_t requested, placed;
    size_t failure_count;
    const sp_scene_placement_failure *failures;
} sp_scene_placement_info;

/* NULL when the scene has no <placement>.  Owned by desc. */
const sp_scene_placement_info *sp_scene_desc_placement(const sp_scene_desc *desc);

size_t sp_scene_desc_object_count(const sp_scene_desc *desc);
const sp_scene_object_info *sp_scene_desc_object(const sp_scene_desc *desc, size_t i);
/* Slot k of object i, and effect e of that slot; NULL out of range. */
const sp_scene_slot_info *sp_scene_desc_slot(const sp_scene_desc *desc, size_t object,
                                             size_t slot);
const sp_scene_effect_info *sp_scene_desc_effect(const sp_scene_desc *desc, size_t object,
                                                 size_t slot, size_t effect);

#ifdef __cplusplus
}
#endif
#endif
