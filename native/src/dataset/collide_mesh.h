/*
 * collide_mesh.h - exact mesh-against-mesh tests for placement
 * (<place collide="mesh">, docs/format-scenario.md#mesh-collisions) and the
 * triangles of a model for the physics engine (settle.h).
 *
 * A collision mesh is a model's triangles in its own space with a bounding
 * volume hierarchy over them, built once per model when the sampler is
 * bound and then only read (shared by every sampling thread).  Two meshes
 * under their object-to-world matrices (rotation times uniform scale,
 * translation; row-major 4x4 as in the scene files) collide when
 *   - two of their triangles are closer than the gap (spacing), or cross
 *     each other at gap 0, or
 *   - one is inside the other: a vertex of one inside the other, which
 *     must then be closed (every edge shared by exactly two triangles);
 *     the inside test is the parity of a ray's crossings.
 * Everything is deterministic: the hierarchy is built by a median split with
 * ties broken by triangle index, and traversed in a fixed order.
 */
#ifndef SP_COLLIDE_MESH_H
#define SP_COLLIDE_MESH_H

#include <stddef.h>
#include <stdint.h>

#include "synthpipe/database.h"

typedef struct sp__cnode {
    double lo[3], hi[3];         /* bounds of the node's triangles */
    uint32_t first, count;       /* leaf (count > 0): order[first .. first+count) */
    uint32_t left;               /* inner node (count == 0): children left, left+1 */
} sp__cnode;

typedef struct sp__cmesh {
    size_t nv, nt;
    double *v;                   /* 3 doubles per vertex, model space */
    uint32_t *tri;               /* 3 vertex indices per triangle */
    uint32_t *order;             /* triangle order of the leaves */
    sp__cnode *node;             /* node 0: the root */
    size_t nnode;
    int closed;                  /* every edge shared by exactly two triangles */
} sp__cmesh;

/* The collision mesh of model m: a mesh model's .spm triangles, or a
 * primitive cube's 12 and a plane's 2 triangles.  Spheres and cylinders
 * have none: *out = NULL and SP_OK (their box is their collider).  On a
 * bad file a static reason in *why and SP_ERROR_IO / SP_ERROR_INVALID_INPUT.
 * *out is owned by the caller (sp__cmesh_free). */
sp_status sp__cmesh_load(const sp_database *db, const sp_model_info *m, sp__cmesh **out,
                         const char **why);
/* Build from arrays (copied): nv vertices (3 doubles each), nt triangles. */
sp_status sp__cmesh_new(const double *v, size_t nv, const uint32_t *tri, size_t nt,
                        sp__cmesh **out);
void sp__cmesh_free(sp__cmesh *m);

/* 1 when a under ma and b under mb collide (see above) with the gap
 * (metres, >= 0). */
int sp__cmesh_overlap(const sp__cmesh *a, const double ma[16], const sp__cmesh *b,
                      const double mb[16], double gap);

/* Building blocks, exposed for the tests: the distance between two
 * triangles (0 when they intersect), and 1 when an edge of one crosses the
 * other. */
double sp__tri_tri_distance(const double a[3][3], const double b[3][3]);
int sp__tri_tri_cross(const double a[3][3], const double b[3][3]);
/* 1 when point p (model space) is inside closed mesh m (ray parity). */
int sp__cmesh_inside(const sp__cmesh *m, const double p[3]);

#endif
