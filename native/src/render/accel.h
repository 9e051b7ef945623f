/*
 * accel.h - ray traversal for the renderer (libsynthpipe internal), on top of
 * Embree 3 (cmake/embree.cmake).  Two levels:
 *
 *   sp__blas  one model's mesh: an Embree scene with one triangle geometry
 *             that shares the mesh's arrays (no copy), built once with
 *             RTC_BUILD_QUALITY_HIGH and RTC_SCENE_FLAG_ROBUST (watertight),
 *             reused by every frame that shows the model;
 *   sp__tlas  one frame: instances of BLASes with object-to-world
 *             transforms (RTC_GEOMETRY_TYPE_INSTANCE).  Instance i of the
 *             arrays given to sp__tlas_new has Embree geometry id i.
 *
 * Rays: world space, org + t dir for tnear <= t <= tfar; dir need not be
 * unit (t is then in units of |dir|).  Hits report the instance index, the
 * triangle (primitive) index of its mesh and Embree's barycentrics (u, v):
 * p = (1-u-v) p0 + u p1 + v p2, to be passed to sp__mesh_surface.  Rays with
 * a zero or non-finite direction, a non-finite origin, tnear < 0, a NaN
 * tfar or tnear > tfar miss (tfar may be INFINITY).
 *
 * Alpha cut-out: sp__tlas_set_alpha installs a callback asked about every
 * candidate hit; when it returns 0 the hit is ignored (the surface is
 * transparent there) and traversal goes on.  It is implemented with the
 * Embree 3 intersection-context filter (RTCIntersectContext.filter, enabled
 * by RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION on every BLAS and TLAS) rather
 * than with per-geometry filters: a BLAS is shared by many TLASes (frames)
 * with different callbacks, and the context (extended with the TLAS) is what
 * knows which frame is traced.  The instance index comes from the hit's
 * instID.  Without a callback no filter runs at all.  Candidates may be
 * offered in any order and more than once (Embree may test a triangle
 * twice), so the callback must be a pure function of its arguments.
 *
 * Threads: sp__tlas_intersect / sp__tlas_occluded may be called from any
 * number of threads at once on one TLAS (each call has its own context).
 * Building (sp__blas_new, sp__tlas_new) and freeing may also be called from
 * several threads; they are serialised per device (to attribute Embree's
 * memory to each BLAS).  sp__tlas_set_alpha must not race with tracing.
 *
 * Determinism: the hit a ray reports depends only on the geometry, the
 * transforms and the ray, not on how many threads trace or built the BVHs
 * (tests/test_accel.c compares 1-thread and all-thread BVH builds of a
 * 200000-triangle mesh, with rays aimed at vertices and edges, and 4 threads
 * tracing one TLAS).  What Embree does not promise is the choice between two
 * triangles hit at exactly the same t (a ray through a shared edge): for one
 * built TLAS it is always the same, and in the tests it did not depend on
 * the build threads either.
 *
 * Lifetimes: the device must outlive its BLASes and TLASes; a mesh must
 * outlive its BLAS and a BLAS the TLASes that instance it.
 *
 * Errors: as mesh.h ("embree: what is wrong" messages, owned, in *error).
 */
#ifndef SP_ACCEL_H
#define SP_ACCEL_H

#include <stddef.h>
#include <stdint.h>
#include "render/mesh.h"
#include "synthpipe/status.h"
#include "render/vecmath.h"

#ifdef __cplusplus
extern "C" {
#endif

/* An Embree device (RTCDevice).  Embree errors are reported through the
 * statuses and messages of the functions below. */
typedef struct sp__accel_device sp__accel_device;
sp_status sp__accel_device_new(sp__accel_device **out, char **error);
/* The same with at most `threads` build threads (Embree's "threads=N"
 * config; 0 = all hardware threads, as sp__accel_device_new).  Tracing
 * threads are the caller's and are not limited by this. */
sp_status sp__accel_device_new_threads(unsigned threads, sp__accel_device **out, char **error);
void sp__accel_device_free(sp__accel_device *dev);   /* NULL allowed */

/* One model's geometry.  The mesh is shared (not copied) and must outlive
 * the BLAS.  SP_ERROR_INVALID_ARGUMENT for an empty mesh or NULL argument,
 * SP_ERROR_OUT_OF_MEMORY, SP_ERROR_INVALID_INPUT for other Embree errors. */
typedef struct sp__blas sp__blas;
sp_status sp__blas_new(sp__accel_device *dev, const sp__mesh *mesh, sp__blas **out,
                       char **error);
void sp__blas_free(sp__blas *blas);                   /* NULL allowed */
/* Embree's memory for this BLAS (measured through the device's memory
 * monitor around the build; the mesh's own arrays are not included: see
 * sp__mesh.bytes). */
size_t sp__blas_bytes(const sp__blas *blas);

/* A frame: count instances, instance i showing blas[i] with
 * object_to_world[i].  The same BLAS may appear any number of times.  A
 * singular or non-finite transform gives SP_ERROR_INVALID_ARGUMENT (leave
 * such objects out).  count may be 0 (every ray misses). */
typedef struct sp__tlas sp__tlas;
sp_status sp__tlas_new(sp__accel_device *dev, const sp__blas *const *blas,
                       const sp__xform *object_to_world, size_t count, sp__tlas **out,
                       char **error);
void sp__tlas_free(sp__tlas *tlas);                   /* NULL allowed */

/* Alpha cut-out: 0 = transparent at this point (ignore the hit), else opaque.
 * (u, v) are the barycentrics of triangle prim of instance `instance`. */
typedef int (*sp__alpha_fn)(void *user, uint32_t instance, uint32_t prim, float u, float v);
/* Install (fn != NULL) or remove (fn == NULL) the callback of a TLAS. */
void sp__tlas_set_alpha(sp__tlas *tlas, sp__alpha_fn fn, void *user);

typedef struct sp__hit {
    float t, u, v;
    uint32_t instance, prim;   /* instance: index into the arrays given to sp__tlas_new */
} sp__hit;
/* The closest hit with tnear <= t <= tfar: 1 and *hit filled, or 0 (miss,
 * *hit untouched). */
int sp__tlas_intersect(const sp__tlas *tlas, sp__v3 org, sp__v3 dir, float tnear, float tfar,
                       sp__hit *hit);
/* 1 when some (non-transparent) surface lies at tnear <= t <= tfar. */
int sp__tlas_occluded(const sp__tlas *tlas, sp__v3 org, sp__v3 dir, float tnear, float tfar);

#ifdef __cplusplus
}
#endif
#endif
