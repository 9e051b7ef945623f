/*
 * sampler_physics.h - the sampler's side of exact mesh collisions and of
 * settling (docs/format-scenario.md#mesh-collisions, #settling): the
 * collision meshes read at binding, the simulation of a resolved scene.
 * Glue between sampler_place.c and collide_mesh.h / settle.h.
 */
#ifndef SP_SAMPLER_PHYSICS_H
#define SP_SAMPLER_PHYSICS_H

#include "synthpipe/status.h"

struct sp_sampler;
struct sp_scene;

/* Binding (from sp__sampler_bind_place): when an object has
 * <place collide="mesh"> or settle="true", the collision mesh of every
 * candidate model of every object.  Problems go to diag; returns the
 * number of errors, -1 when out of memory. */
int sp__sampler_bind_physics(struct sp_sampler *s, sp_diagnostics *diag, const char *path);
/* Free what binding read (from sp__place_bind_free). */
void sp__place_bind_free_meshes(struct sp__place_bind *b);

/* Resolving, after placement and before framing: when a placed present
 * instance settles, simulate every present object (the settling ones
 * dynamic, the others fixed colliders) and write the settled matrices. */
sp_status sp__scene_settle(struct sp_scene *scene);

#endif
