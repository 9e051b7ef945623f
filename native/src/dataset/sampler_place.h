/*
 * sampler_place.h - counts, placement and camera framing of a scene
 * (docs/format-scenario.md#counts-and-instances, #place, #aim-and-framing):
 * the glue between the sampler (sampler*.c) and the geometry of
 * placement.h and framing.h.
 */
#ifndef SP_SAMPLER_PLACE_H
#define SP_SAMPLER_PLACE_H

#include "dataset/placement.h"
#include "synthpipe/status.h"

struct sp_sampler;
struct sp_scene;

/* What binding prepares: the bounds of every model an object may show. */
typedef struct sp__place_bind {
    int active;                  /* the scenario places or frames something */
    double *bounds;              /* per database model: lo x y z, hi x y z */
    unsigned char *bounds_ok;    /* per database model */
    sp__surface *surfaces;       /* per database model: its supports ... */
    size_t *surface_first;       /* ... starting here (model_count + 1 entries) */
    /* sampler_physics.c: when an object collides by mesh or settles */
    struct sp__cmesh **meshes;   /* per database model, owned; NULL: none/unused */
    size_t model_count;
    struct sp__bg_geom *bg;      /* per database background (sampler_geometry.h) */
    size_t bg_count;
} sp__place_bind;

/* What resolving a scene decides. */
typedef struct sp__scene_place {
    unsigned char *present;      /* per scenario object: in the scene */
    sp__place_item *items;       /* per scenario object */
    unsigned *attempt;           /* per scenario param: the try its u is from */
    size_t requested, placed;    /* placed instances: present, and placed */
    int framing;                 /* the scene was framed (aim or <framing>) */
    unsigned frame_attempts;     /* camera tries used */
    unsigned frame_chosen;       /* the try kept (0: the sample's camera) */
    int frame_ok;                /* the <framing> constraint is met */
    double frame_visible;        /* least visible fraction of a constrained object */
    double frame_inside;         /* least in-frame fraction */
    long aim;                    /* aim="instance": the aimed object index, -1 */
    /* settling (sampler_physics.c) */
    int settled;                 /* a simulation ran */
    size_t settle_bodies;        /* dynamic bodies */
    size_t settle_colliders;     /* fixed colliders (not counting the ground) */
    unsigned settle_steps;       /* steps run */
    double settle_step;          /* seconds per step */
    unsigned settle_iterations;  /* solver iterations per step */
    int settle_resting;          /* every body at rest at the end */
    double settle_speed;         /* largest point speed at the end, m/s */
} sp__scene_place;

/* Binding, after the models are bound: reads the bounds of every candidate
 * model when the scenario places or frames, and checks <on> supports.
 * Problems go to diag ("path:line: ..."); returns the number of errors,
 * -1 when out of memory. */
int sp__sampler_bind_place(struct sp_sampler *s, sp_diagnostics *diag, const char *path);
void sp__place_bind_free(sp__place_bind *b);

/* Resolving, after the object matrices and the camera are built: the
 * instance counts, the placement, the camera's aim and framing (camera and
 * object matrices rebuilt, the used coordinates written back into the
 * scene's values). */
sp_status sp__scene_resolve_place(struct sp_scene *scene);
void sp__scene_place_free(sp__scene_place *p);

#endif
