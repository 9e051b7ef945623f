/*
 * synthpipe/database.h - the materials database.
 *
 * A database is a folder (docs/format-database.md):
 *
 *   database.xml            name, format version, semantic classes, metadata
 *   materials/ *.xml        one <material> per file
 *   models/ *.xml           one <model> per file
 *   environments/ *.xml     one <environment> per file
 *   backgrounds/ *.xml      one <background> per file: a real photo with its
 *                           camera (compositing, docs/format-database.md)
 *   textures/, meshes/, hdri/ ...  the files those refer to
 *
 * sp_database_open() reads and validates everything (well-formedness, the
 * RelaxNG schemas of docs/schemas, cross references, files that must exist
 * inside the folder) and records every problem in the diagnostics.
 *
 * Order: materials, models, environments, backgrounds and classes are held
 * sorted by id
 * (byte-wise strcmp), whatever the order of files on disk, so the index of
 * an item, and therefore every candidate list, is the same on every machine.
 *
 * Ownership: the database owns every struct and string it hands out; they stay
 * valid and unchanged until sp_database_free().  A database is immutable after
 * opening and may be read by several threads at once.
 *
 * The compatibility rule (paper, section 3.2):
 *   - a slot of kind SP_SLOT_TAGS accepts every material that is universal and
 *     shares at least one tag with the slot;
 *   - a slot of kind SP_SLOT_TARGET accepts every material that is targeted
 *     and lists the slot's target;
 *   - a slot of kind SP_SLOT_FIXED always gets its named material.
 *   A material may be universal and targeted at once ("both").
 *
 * Effect acceptance (procedural surface effects, paper section 3.3): which
 * effects (dirt, rust, scratches, icing) a material may wear in a given
 * model's class, sp_database_effects_accepted():
 *   - a material with its own <effects accept="..."/> list: that list decides
 *     (accept="" means none), whatever the class;
 *   - otherwise the class of the model it is used on decides (the class's
 *     effects="..." attribute in database.xml; absent: none).
 */
#ifndef SYNTHPIPE_DATABASE_H
#define SYNTHPIPE_DATABASE_H

#include <stddef.h>
#include <stdint.h>
#include "synthpipe/camera.h"
#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Pools: a bit mask.  An item without a pool belongs to every pool. */
enum {
    SP_POOL_TRAIN = 1u,
    SP_POOL_VAL = 2u,
    SP_POOL_TEST = 4u,
    SP_POOL_ALL = 7u
};

/* Material kinds: a bit mask. */
enum {
    SP_KIND_UNIVERSAL = 1u,
    SP_KIND_TARGETED = 2u
};

/* Procedural effects: a bit mask, bit k is effect type k of the renderer
 * (dirt, rust, scratches, icing, in this order). */
enum {
    SP_EFFECT_DIRT = 1u,
    SP_EFFECT_RUST = 2u,
    SP_EFFECT_SCRATCHES = 4u,
    SP_EFFECT_ICING = 8u,
    SP_EFFECT_ALL = 15u
};

typedef enum sp_colorspace {
    SP_COLORSPACE_SRGB = 0,   /* 8/16-bit color images: decode sRGB to linear */
    SP_COLORSPACE_LINEAR = 1, /* data: roughness, metallic, normal maps, EXR */
} sp_colorspace;

/* A texture bound to one material parameter.  file is relative to the
 * database folder (forward slashes), has been checked to exist inside it.
 * The UV transform maps a mesh UV to a texture lookup coordinate:
 *   uv' = R(rotation) * (uv * scale) + offset,  rotation in degrees. */
typedef struct sp_texture_ref {
    const char *file;          /* NULL: no texture for this parameter */
    sp_colorspace colorspace;
    float scale[2];
    float offset[2];
    float rotation;
} sp_texture_ref;

/* Indices into sp_material_params.texture[]. */
typedef enum sp_material_param {
    SP_PARAM_BASE_COLOR = 0,
    SP_PARAM_METALLIC,
    SP_PARAM_ROUGHNESS,
    SP_PARAM_SPECULAR,
    SP_PARAM_IOR,
    SP_PARAM_TRANSMISSION,
    SP_PARAM_EMISSION,   /* texture multiplies emission_color */
    SP_PARAM_ALPHA,
    SP_PARAM_NORMAL,     /* tangent-space normal map, linear */
    SP_PARAM_COUNT
} sp_material_param;

/* The material model: Blender's Principled BSDF subset.  Colors are linear
 * RGB.  A texture, when present, replaces the constant (for base color and
 * emission it multiplies the constant; see docs/format-database.md). */
typedef struct sp_material_params {
    float base_color[3];      /* default 0.8 0.8 0.8 */
    float metallic;           /* 0..1, default 0 */
    float roughness;          /* 0..1, default 0.5 */
    float specular;           /* 0..1, default 0.5 (F0 = 0.08 * specular) */
    float ior;                /* >= 1, default 1.45 */
    float transmission;       /* 0..1, default 0 */
    float emission_color[3];  /* default 0 0 0 */
    float emission_strength;  /* >= 0, default 0 */
    float alpha;              /* 0..1, default 1 */
    float normal_strength;    /* >= 0, default 1; used only with a normal map */
    sp_texture_ref texture[SP_PARAM_COUNT];
} sp_material_params;

/* Defaults of the fields above (textures absent, scale 1 1). */
void sp_material_params_default(sp_material_params *params);

/* A shader-graph material's node graph (docs/format-graph.md), owned by the
 * database.  Opaque here: what a caller needs of it is its exposed inputs,
 * the values a scenario or palette may set (sp_graph_expose()). */
typedef struct sp_graph sp_graph;

typedef enum sp_graph_value_type {
    SP_GRAPH_FLOAT = 0,   /* 1 number */
    SP_GRAPH_VECTOR = 1,  /* 3 numbers */
    SP_GRAPH_COLOR = 2    /* 4 numbers, RGBA, linear */
} sp_graph_value_type;

typedef struct sp_graph_expose_info {
    const char *name;            /* token, unique in the material */
    sp_graph_value_type type;
    int size;                    /* numbers in value: 1, 3 or 4 */
    int palette;                 /* 1: the colour a palette drives */
    int has_min, has_max;
    float min, max;              /* when has_min / has_max */
    float value[4];              /* the graph's own value */
    int source_line;
} sp_graph_expose_info;

/* The exposed inputs of a graph, in file order.  Strings are owned by the
 * database.  sp_graph_expose() returns SP_ERROR_OUT_OF_RANGE past the end. */
size_t sp_graph_expose_count(const sp_graph *graph);
sp_status sp_graph_expose(const sp_graph *graph, size_t i, sp_graph_expose_info *out);
/* The index of the palette expose (palette="1"), or -1 when there is none. */
long sp_graph_palette_expose(const sp_graph *graph);
/* How many nodes the export dropped (<dropped>); sp_database_warnings()
 * reports each. */
size_t sp_graph_dropped_count(const sp_graph *graph);

typedef struct sp_material_info {
    const char *id;
    const char *name;              /* display name; id when not given */
    unsigned kinds;                /* SP_KIND_* bits; 0: usable only as fixed */
    const char *const *tags;       /* sorted, unique */
    size_t tag_count;
    const char *const *targets;    /* sorted, unique */
    size_t target_count;
    unsigned pools;                /* SP_POOL_* bits */
    sp_material_params params;
    const char *source_file;       /* the file it was read from */
    int source_line;
    int has_effects;               /* 1: the file has <effects accept>, which
                                      decides; 0: the model's class decides */
    unsigned effects;              /* SP_EFFECT_* bits of <effects accept> */
    const sp_graph *graph;         /* NULL: a parameter material (params);
                                      else a shader-graph material: its params
                                      are the defaults and unused, except
                                      base_color, which holds the colour of
                                      its palette input (for palette filters) */
} sp_material_info;

typedef enum sp_slot_kind {
    SP_SLOT_TAGS = 0,   /* dummy placeholder: any universal material sharing a tag */
    SP_SLOT_TARGET = 1, /* dummy placeholder: targeted materials for `target` */
    SP_SLOT_FIXED = 2   /* always `material` */
} sp_slot_kind;

typedef struct sp_slot_info {
    const char *name;              /* unique within the model */
    sp_slot_kind kind;
    const char *const *tags;       /* SP_SLOT_TAGS: sorted, unique, >= 1 */
    size_t tag_count;
    const char *target;            /* SP_SLOT_TARGET */
    size_t material;               /* SP_SLOT_FIXED: index of the material */
    const char *material_id;       /* SP_SLOT_FIXED: its id (NULL otherwise) */
    int source_line;
} sp_slot_info;

typedef enum sp_geometry_kind {
    SP_GEOMETRY_MESH = 0,       /* mesh_file */
    SP_GEOMETRY_PRIMITIVE = 1   /* a built-in shape */
} sp_geometry_kind;

typedef enum sp_primitive {
    SP_PRIMITIVE_PLANE = 0,     /* square in z = 0, side `size`, normal +z */
    SP_PRIMITIVE_CUBE,          /* axis-aligned, side `size`, centred */
    SP_PRIMITIVE_SPHERE,        /* radius size/2, centred */
    SP_PRIMITIVE_CYLINDER,      /* axis z, diameter and height `size`, centred */
    SP_PRIMITIVE_COUNT
} sp_primitive;

/* A support surface of a model: a horizontal rectangle of the model's own
 * space, min..max in x and y at height z, on which the scenario's <place><on>
 * sets other objects (a table top, a shelf; docs/format-database.md#support). */
typedef struct sp_support_info {
    const char *name;              /* token, unique within the model */
    float min[2], max[2];          /* metres, min <= max */
    float z;                       /* metres */
    int source_line;
} sp_support_info;

typedef struct sp_model_info {
    const char *id;
    const char *name;
    const char *class_name;        /* a class of database.xml */
    size_t class_index;            /* index into the database's classes */
    const char *const *tags;       /* model tags, for selection by tag */
    size_t tag_count;
    unsigned pools;
    sp_geometry_kind geometry;
    const char *mesh_file;         /* SP_GEOMETRY_MESH: relative to the db */
    sp_primitive primitive;        /* SP_GEOMETRY_PRIMITIVE */
    float primitive_size;          /* metres, default 1 */
    const sp_slot_info *slots;     /* in file order; primitives have slot 0 */
    size_t slot_count;
    const char *source_file;
    int source_line;
    const sp_support_info *supports;  /* in file order; may be empty */
    size_t support_count;
} sp_model_info;

typedef struct sp_environment_info {
    const char *id;
    const char *name;
    const char *file;              /* HDR image (EXR or Radiance HDR), relative */
    const char *const *tags;       /* e.g. indoor outdoor day night; sorted */
    size_t tag_count;
    float intensity;               /* default multiplier, default 1 */
    unsigned pools;
    const char *source_file;
    int source_line;
} sp_environment_info;

/* A polyline marked on a background photo (a lane, a path), in pixels. */
typedef struct sp_background_trajectory {
    const char *name;              /* may be NULL */
    const double *points;          /* u0 v0 u1 v1 ...: 2 * point_count numbers */
    size_t point_count;            /* >= 2 */
    int source_line;
} sp_background_trajectory;

typedef enum sp_background_labels {
    SP_BACKGROUND_LABELS_NONE = 0,
    SP_BACKGROUND_LABELS_COCO = 1,   /* a COCO instances file and the photo's file_name */
    SP_BACKGROUND_LABELS_KITTI = 2   /* a KITTI label file */
} sp_background_labels;

/*
 * A background: a real photo and what is known about it (docs/format-
 * database.md#backgrounds).  The camera is always in synthpipe's pixel
 * convention (synthpipe/camera.h), whatever the file gave; cam_to_world is
 * always set (from <ground> or <pose>).
 */
typedef struct sp_background_info {
    const char *id;
    const char *name;
    const char *image;             /* the photo, relative to the folder */
    uint32_t width, height;        /* its size in pixels */
    const char *const *tags;       /* sorted */
    size_t tag_count;
    unsigned pools;
    sp_intrinsics camera;
    int has_distortion;            /* OpenCV / Brown-Conrady k1 k2 p1 p2 k3 */
    double distortion[5];
    int has_ground;                /* the pose came from <ground> */
    double ground_height, ground_pitch, ground_roll;   /* metres, degrees */
    double cam_to_world[16];       /* row-major; the ground is z = 0 */
    const char *depth;             /* depth map, relative; NULL when none */
    double depth_scale;            /* metres per stored unit (default 1) */
    const char *occupancy;         /* free-floor mask, relative; NULL when none */
    const sp_background_trajectory *trajectories;
    size_t trajectory_count;
    const char *environment;       /* lighting: an environment id; NULL for none */
    double environment_rotation;   /* degrees */
    int has_sun;
    double sun_direction[3];       /* unit, towards the sun (world) */
    double sun_strength;
    sp_background_labels labels;
    const char *labels_file;       /* relative; NULL without labels */
    const char *labels_image;      /* COCO: the photo's file_name in it */
    const char *source_file;
    int source_line;
} sp_background_info;

typedef struct sp_class_info {
    const char *name;
    uint32_t id;                   /* >= 1, unique; 0 is background */
    int source_line;               /* in database.xml */
    unsigned effects;              /* SP_EFFECT_* bits of effects="...": what
                                      its models' materials accept when the
                                      material has no list of its own */
} sp_class_info;

typedef struct sp_meta_entry {
    const char *key;
    const char *value;
} sp_meta_entry;

typedef struct sp_database sp_database;

/* Open and validate the database in folder `dir`.  On SP_ERROR_INVALID_INPUT
 * *out is NULL and diag (which may not be NULL) holds every problem. */
sp_status sp_database_open(const char *dir, sp_diagnostics *diag,
                           sp_database **out);
void sp_database_free(sp_database *db);

const char *sp_database_dir(const sp_database *db);   /* as given to open */
const char *sp_database_name(const sp_database *db);
size_t sp_database_meta_count(const sp_database *db);
const sp_meta_entry *sp_database_meta(const sp_database *db, size_t i);

size_t sp_database_material_count(const sp_database *db);
const sp_material_info *sp_database_material(const sp_database *db, size_t i);
size_t sp_database_model_count(const sp_database *db);
const sp_model_info *sp_database_model(const sp_database *db, size_t i);
size_t sp_database_environment_count(const sp_database *db);
const sp_environment_info *sp_database_environment(const sp_database *db,
                                                   size_t i);
size_t sp_database_background_count(const sp_database *db);
const sp_background_info *sp_database_background(const sp_database *db, size_t i);
size_t sp_database_class_count(const sp_database *db);
const sp_class_info *sp_database_class(const sp_database *db, size_t i);

/* Look-ups by id (binary search); SP_ERROR_NOT_FOUND when absent. */
sp_status sp_database_find_material(const sp_database *db, const char *id,
                                    size_t *index);
sp_status sp_database_find_model(const sp_database *db, const char *id,
                                 size_t *index);
sp_status sp_database_find_environment(const sp_database *db, const char *id,
                                       size_t *index);
sp_status sp_database_find_background(const sp_database *db, const char *id,
                                      size_t *index);
sp_status sp_database_find_class(const sp_database *db, const char *name,
                                 size_t *index);

/* Appends the database's warnings to diag: things that are not errors but
 * that a person should know, e.g. each node a graph material lost in the
 * export (<dropped>), as "FILE:LINE: warning: ...".  synthpipe check prints
 * them. */
void sp_database_warnings(const sp_database *db, sp_diagnostics *diag);

/* 1 when `material` may fill `slot` by the rule above, else 0. */
int sp_material_fits_slot(const sp_material_info *material,
                          const sp_slot_info *slot);

/* The SP_EFFECT_* bits `material` accepts on a model of class `cls` (NULL:
 * no class), by the acceptance rule above. */
unsigned sp_database_effects_accepted(const sp_material_info *material,
                                      const sp_class_info *cls);

/* The name of one SP_EFFECT_* bit ("dirt", ...); NULL for anything else. */
const char *sp_effect_name(unsigned effect_bit);

/* The candidates for a slot among the materials whose pools intersect
 * pool_mask, in database (id) order.  Writes up to `capacity` material
 * indices to out (out may be NULL when capacity is 0) and the full count to
 * *count.  A fixed slot has exactly one candidate, whatever its pools. */
sp_status sp_database_slot_candidates(const sp_database *db,
                                      const sp_slot_info *slot,
                                      unsigned pool_mask, size_t *out,
                                      size_t capacity, size_t *count);

#ifdef __cplusplus
}
#endif
#endif
