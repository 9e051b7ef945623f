/*
 * settle.h - settling placed objects with the Open Dynamics Engine
 * (<place settle="true">, docs/format-scenario.md#settling).
 *
 * One simulation per scene: the ground plane z = 0, every body of the
 * problem in array order (dynamic ones fall under gravity, the others are
 * fixed colliders), a fixed step and a fixed number of solver iterations,
 * no threads, a fresh ODE state per call, serialised by one process-wide
 * lock (ODE keeps global state: its collider caches and the random order of
 * its solver's constraints, reseeded at every call).  The result is a
 * function of the problem alone, whatever thread runs it.
 *
 * Colliders: mesh models are ODE triangle meshes (their .spm triangles,
 * collide_mesh.h), primitive cubes ODE boxes, spheres ODE spheres,
 * cylinders ODE cylinders; planes are never dynamic.  Mass: uniform
 * density over the model's bounding box (its centre is the centre of mass).
 *
 * This is the only file of synthpipe that includes ODE's headers; built
 * without ODE (-DSP_WITH_ODE=OFF) sp__settle_available() is 0 and the
 * scenario check refuses settle="true".
 */
#ifndef SP_SETTLE_H
#define SP_SETTLE_H

#include <stddef.h>

#include "dataset/collide_mesh.h"
#include "synthpipe/database.h"

typedef struct sp__settle_body {
    const sp__cmesh *mesh;       /* a mesh model's triangles, or NULL ... */
    sp_primitive primitive;      /* ... this primitive of side/diameter size */
    double size;
    double lo[3], hi[3];         /* model-space bounds */
    double matrix[16];           /* in: the placed pose; out (dynamic): settled */
    int dynamic;                 /* 1: simulated; 0: a fixed collider */
} sp__settle_body;

typedef struct sp__settle_params {
    double time;                 /* seconds simulated at most */
    double step;                 /* seconds per step */
    unsigned iterations;         /* solver iterations per step */
    double rest_speed;           /* m/s: at rest below it (points of the body's box) */
    double rest_time;            /* s: at rest that long: stop early */
} sp__settle_params;

#define SP__SETTLE_PARAMS_DEFAULT {2.0, 1.0 / 240.0, 40, 0.01, 0.25}

typedef struct sp__settle_result {
    unsigned steps;              /* steps simulated */
    int resting;                 /* 1: every dynamic body at rest at the end */
    double speed;                /* the largest point speed at the end, m/s */
} sp__settle_result;

/* 1 when this build has ODE. */
int sp__settle_available(void);
/* Simulate (see above).  SP_ERROR_OUT_OF_MEMORY; SP_ERROR_INVALID_INPUT when
 * built without ODE (the scenario check refuses settling first). */
sp_status sp__settle_run(sp__settle_body *bodies, size_t n, const sp__settle_params *p,
                         sp__settle_result *r);

#endif
