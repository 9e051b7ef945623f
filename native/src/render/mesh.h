/*
 * mesh.h - triangle meshes for the renderer (libsynthpipe internal): the
 * `.spm` mesh file (docs/format-mesh.md), the built-in primitives of
 * synthpipe/database.h, and the shading data at a ray hit.
 *
 * Space: object space of the model (metres, Z up, right-handed).  Triangles
 * are counter-clockwise seen from their front side; the geometric normal is
 * normalize(cross(p1 - p0, p2 - p0)).
 *
 * Errors: functions that can fail return an sp_status.  When `error` is not
 * NULL, *error receives on failure an owned message (free() it; NULL when out
 * of memory) of the form "PATH: what is wrong", and NULL on success.  Bad,
 * truncated or hostile files give an error status, never a crash.
 *
 * Thread safety: a loaded mesh is immutable; sp__mesh_surface may be called
 * from any number of threads at once.
 */
#ifndef SP_MESH_H
#define SP_MESH_H

#include <stddef.h>
#include <stdint.h>
#include "synthpipe/database.h" /* sp_primitive */
#include "synthpipe/status.h"
#include "render/vecmath.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The file's header: constants, limits of the counts and flags
 * (SP__MESH_MAX_*, SP__MESH_FLAG_*), read by sp__spm_read_header. */
#include "base/spm.h"

/* Tessellation of the primitives (docs/format-mesh.md). */
#define SP__SPHERE_SEGMENTS 64   /* around z */
#define SP__SPHERE_RINGS 32      /* pole to pole */
#define SP__CYLINDER_SEGMENTS 64

typedef struct sp__mesh {
    uint32_t vertex_count, triangle_count, slot_count;
    float *positions;    /* 3 per vertex (object space); allocated with one
                            extra float after the last vertex, which Embree
                            needs (16-byte loads of the last vertex) */
    float *normals;      /* 3 per vertex, unit or (0,0,0); NULL: flat shading */
    float *uvs;          /* 2 per vertex; NULL: none (uv = 0) */
    float *colors;       /* 4 per vertex (RGBA, linear): the colour attribute; NULL: none */
    uint32_t *indices;   /* 3 per triangle, counter-clockwise seen from the front */
    uint16_t *slots;     /* per triangle, < slot_count */
    float *tangents;     /* 4 per triangle corner (x y z sign), object space, or NULL:
                            sp__mesh_tangents computes them */
    float *pointiness;   /* per vertex, Cycles' Pointiness, or NULL: sp__mesh_topology
                            computes it (with island_random) */
    float *island_random;/* per triangle, Cycles' Random Per Island, or NULL */
    float bounds_min[3], bounds_max[3];  /* of all vertices */
    size_t bytes;        /* heap bytes held, for the resource cache */
} sp__mesh;

/*
 * sp__mesh_load - read and validate a `.spm` file.  model_slot_count: the
 * number of material slots of the model the mesh belongs to; the file's
 * slot_count must not exceed it.  Vertex normals are normalized (one that
 * is unit within 2e-6 is kept bit for bit, so that sp__mesh_write writes
 * back the same bytes; a zero normal stays zero: the face normal is used,
 * see sp__mesh_surface).
 *
 * On success *out holds the mesh (its previous contents are overwritten, not
 * freed); on failure *out is zeroed.  Statuses: SP_ERROR_IO (cannot open or
 * read the file), SP_ERROR_INVALID_INPUT (not a mesh file, truncated,
 * inconsistent), SP_ERROR_OUT_OF_RANGE (counts beyond the limits above),
 * SP_ERROR_OUT_OF_MEMORY, SP_ERROR_INVALID_ARGUMENT (NULL path or out).
 */
sp_status sp__mesh_load(const char *path, uint32_t model_slot_count, sp__mesh *out,
                        char **error);

/*
 * sp__mesh_primitive - build a primitive (geometry and UV layout in
 * docs/format-mesh.md).  size > 0 and finite.  All triangles use slot 0
 * (slot_count 1); normals and UVs are always present.  Statuses:
 * SP_ERROR_INVALID_ARGUMENT (unknown shape, bad size, NULL out),
 * SP_ERROR_OUT_OF_MEMORY.  On failure *out is zeroed.
 */
sp_status sp__mesh_primitive(sp_primitive shape, float size, sp__mesh *out);

/*
 * sp__mesh_write - write a mesh as a `.spm` file, atomically (a temporary
 * file renamed over path).  Flags follow normals/uvs != NULL.  The mesh is
 * checked first as sp__mesh_load would check it (SP_ERROR_INVALID_ARGUMENT
 * with a message naming path).  SP_ERROR_IO when the file cannot be written.
 */
sp_status sp__mesh_write(const char *path, const sp__mesh *mesh, char **error);

/*
 * sp__mesh_tangents - the UV map's tangents per triangle corner, as Blender
 * computes them for Cycles (MikkTSpace, Mikkelsen 2008): each triangle's
 * tangent is the direction of dP/du (sign: the orientation of its UV
 * triangle); a corner's tangent is the sum of the tangents, projected onto
 * the plane of the corner's normal and weighted by the corner angle in that
 * plane, of the triangles that share the corner's position, normal and UV
 * and have the same orientation, normalised; the sign is the orientation
 * (+1 or -1).  (MikkTSpace also splits such a fan where it is not connected
 * by edges, and fills degenerate triangles from their neighbours: not done;
 * a triangle without UV area gets zero tangents.)  Sets mesh->tangents
 * (replaced if there); a mesh without UVs gets none (SP_OK, NULL).
 * SP_ERROR_OUT_OF_MEMORY.  Not thread-safe on the mesh: call before sharing
 * it.
 */
sp_status sp__mesh_tangents(sp__mesh *mesh);

/* Cycles 3.4's Geometry Pointiness and Random Per Island
 * (intern/cycles/blender/mesh.cpp, attr_create_pointiness and
 * attr_create_random_per_island), computed from the triangles
 * (docs/shader-nodes.md#pointiness-and-random-per-island):
 *  - pointiness, per vertex: vertices closer than sqrt(FLT_EPSILON) are
 *    welded; each welded vertex's normal is the normalised sum of its
 *    duplicates' Blender vertex normals (the corner-angle weighted face
 *    normals; vertices at exactly the same position count as one Blender
 *    vertex, split by the export); raw = acos(N . mean of the unit vectors
 *    along its distinct edges) / pi, then averaged with its edge
 *    neighbours' raw values;
 *  - island_random, per triangle: hash_uint_to_float of the union-find root
 *    (union by rank, Cycles' DisjointSet) of its first vertex, the sets
 *    joined over the edges in the order the triangles first name them
 *    ((a,b), (b,c), (c,a)), then over vertices at exactly the same position
 *    (the exporter's seams).
 * Triangles naming a vertex twice are left out (Blender drops them).  Fills
 * mesh->pointiness and mesh->island_random (and counts them in bytes);
 * nothing when both are set already.  SP_ERROR_OUT_OF_MEMORY leaves the mesh
 * as it was. */
sp_status sp__mesh_topology(sp__mesh *mesh);

/* Pointiness at barycentrics (u, v) of triangle prim (Cycles interpolates the
 * vertex values) and the triangle's Random Per Island; 0.5 and 0 when
 * sp__mesh_topology has not run. */
void sp__mesh_topology_at(const sp__mesh *mesh, uint32_t prim, float u, float v,
                          float *pointiness, float *island_random);

/* The interpolated (not normalised) tangent of the corner tangents at the
 * barycentrics (u, v) of prim, its interpolated sign, and the interpolated
 * (not normalised) vertex normal there (the unit geometric normal of a flat
 * triangle), all object space, as Cycles' tangent-space normal map reads
 * them; tangent (0,0,0) and sign 1 without tangents. */
sp__v3 sp__mesh_tangent_at(const sp__mesh *mesh, uint32_t prim, float u, float v, float *sign,
                           sp__v3 *normal);

/* Free the arrays and zero the struct.  NULL and zeroed meshes are allowed. */
void sp__mesh_free(sp__mesh *mesh);

/*
 * Shading data at a hit: barycentrics (u, v) of triangle `prim` as Embree
 * reports them (p = (1-u-v) p0 + u p1 + v p2).  All in object space:
 *   p     interpolated position;
 *   ng    unit geometric normal, normalize(cross(p1 - p0, p2 - p0)) (front
 *         side); (0,0,1) for a degenerate (zero-area) triangle;
 *   n     unit shading normal: the interpolated vertex normals, normalized;
 *         ng when the mesh has no normals, when one of the triangle's three
 *         vertex normals is zero, or when the interpolation is zero;
 *   uv    interpolated UVs ((0,0) without UVs);
 *   color interpolated colour attribute (RGBA; (0,0,0,0) without one);
 *   dpdu, dpdv  dp/du and dp/dv of the triangle's UV mapping (not
 *         normalized: metres per UV unit), for normal mapping; when the UVs
 *         are degenerate (no UVs, zero UV area, or parallel results) an
 *         arbitrary orthonormal pair with cross(dpdu, dpdv) = ng;
 *   slot  the triangle's material slot.
 * prim must be < triangle_count (not checked beyond an assertion).
 */
typedef struct sp__surface {
    sp__v3 p, n, ng, dpdu, dpdv;
    float uv[2];
    float color[4];
    uint32_t slot;
} sp__surface;
void sp__mesh_surface(const sp__mesh *mesh, uint32_t prim, float u, float v, sp__surface *out);

/*
 * The world-space shading normal at the hit s = sp__mesh_surface(mesh,
 * prim, u, v) of an object with the inverse transform to_object, as Cycles
 * computes it: Cycles applies the object transform to the vertices and
 * vertex normals of a mesh (every mesh of a final render that one object
 * uses), so it interpolates the *world* vertex normals, each transformed by
 * the inverse transpose and normalised, and normalises the sum.  Under a
 * rotation with uniform scale that is the transformed interpolated normal
 * (what this returns then, computed that way); under non-uniform scale the
 * two differ (by up to 0.008 on a sphere scaled 1 : 0.8 : 1.2).  Flat
 * triangles (s->n == s->ng): the transformed geometric normal.  Unit.
 */
sp__v3 sp__mesh_normal_world(const sp__mesh *mesh, uint32_t prim, float u, float v,
                             const sp__surface *s, const sp__xform *to_object);

#ifdef __cplusplus
}
#endif
#endif
