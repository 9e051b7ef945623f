/*
 * svm.h - the shader VM: runs a compiled program (compile.h) at one shading
 * point and yields the weighted closures, the emission and the holdout
 * there (docs/format-graph.md "Evaluation").
 *
 * Conventions are Cycles': N and Ng face the viewer's side of the surface
 * (flipped for a back-facing hit, `backfacing` set), I points from the
 * surface to the viewer.  Texture coordinates: Generated = object-space
 * position normalised to the object's bounding box, Object = object-space
 * position, UV = (u, v, 0), Normal = N in object space, Camera = camera space
 * (x right, y up, z the distance in front), Window = (x, y) in [0,1] over
 * the image (origin bottom-left), 0; Reflection = the mirror of I about N
 * (world).
 *
 * Bump: the height is evaluated at P, P + dPdx and P + dPdy, as Cycles 3.4
 * does with its compact ray differentials: dPdx, dPdy = bump_step times
 * the orthonormal pair of Ng (make_orthonormals), bump_step the pixel
 * footprint at the point (sp__svm_path); the UVs shift with the point.
 * Cycles' svm_node_set_bump formula turns the differences into a normal,
 * then ensure_valid_reflection.
 *
 * Pure and thread-safe: everything is in the arguments.
 */
#ifndef SP_SHADER_SVM_H
#define SP_SHADER_SVM_H

#include "render/shader/closure.h"
#include "render/shader/compile.h"
#include "render/texture.h"
#include "render/vecmath.h"

/* Light Path flags of the ray that found the point. */
#define SP__PATH_CAMERA 1u
#define SP__PATH_DIFFUSE 2u
#define SP__PATH_GLOSSY 4u
#define SP__PATH_SINGULAR 8u
#define SP__PATH_REFLECT 16u
#define SP__PATH_TRANSMIT 32u
#define SP__PATH_SHADOW 64u

#define SP__SVM_MAX_CLOSURES 16  /* descriptions a program may emit per point */

typedef struct sp__svm_ctx {
    sp__v3 P, N, Ng, I;          /* world; N, Ng towards the viewer's side */
    int backfacing;              /* the ray hit the back of the surface */
    sp__v3 dpdu, dpdv;           /* world surface tangents (UV parameterisation) */
    float uv[2];
    float color[4];              /* the mesh's colour attribute (RGBA), 0 without one */
    int has_color;
    /* object space, as sp__mesh_tangent_at gives them: the UV map's tangent
     * (0,0,0: none) and sign, the interpolated vertex normal (not normalised) */
    sp__v3 tangent_obj, normal_obj;
    float tangent_sign;
    float pointiness;            /* Geometry Pointiness (interpolated), Random Per Island */
    float island_random;
    float bary[2];               /* the triangle's barycentrics (u, v) as Embree gives them:
                                    P = (1-u-v) p0 + u p1 + v p2 (Parametric) */
    const sp__xform *to_world, *to_object;
    sp__v3 bbox_min, bbox_max;   /* object space, for Generated */
    sp__v3 object_location;      /* world */
    float object_random;         /* Object Info Random */
    float object_index, material_index;
    const sp__xform *world_to_camera; /* Blender camera space: x right, y up, -z forward */
    double fx, fy, cx, cy;       /* pinhole intrinsics, pixels */
    double width, height;
    unsigned path;               /* SP__PATH_* */
    float ray_length;
    int ray_depth, diffuse_depth, glossy_depth, transmission_depth, transparent_depth;
    float bump_step;             /* finite-difference step, world units (> 0) */
    const float *constants;      /* the slot's (sp__program_constants) */
    const sp__texture *const *images; /* the program's images, loaded */
} sp__svm_ctx;

typedef struct sp__svm_result {
    sp__closure_desc closures[SP__SVM_MAX_CLOSURES];
    int closure_count;
    int closures_dropped;        /* beyond SP__SVM_MAX_CLOSURES */
    sp__v3 emission;             /* radiance */
    float holdout;               /* sum of Holdout weights */
    sp__v3 normal;               /* the surface normal after displacement (N if none) */
} sp__svm_result;

void sp__svm_eval(const sp__program *p, const sp__svm_ctx *ctx, sp__svm_result *out);

/* What the renderer knows of a hit, for sp__svm_ctx_for_hit.  World space;
 * ng and ns the outward (front-side) normals. */
typedef struct sp__svm_hit {
    sp__v3 p, ng, ns, dpdu, dpdv;
    sp__v3 tangent_obj, normal_obj; /* see sp__svm_ctx */
    float tangent_sign;
    float color[4];
    int has_color;
    float uv[2], bary[2];
    float pointiness, island_random; /* see sp__svm_ctx (0.5 and 0 without sp__mesh_topology) */
    const sp__xform *to_world, *to_object;
    const float *bbox_min, *bbox_max; /* object space, 3 floats each */
    float object_random;
} sp__svm_hit;

typedef struct sp__svm_camera {
    const sp__xform *world_to_camera;
    double fx, fy, cx, cy, width, height;
} sp__svm_camera;

typedef struct sp__svm_path {
    unsigned flags;              /* SP__PATH_* */
    float length;                /* of the ray that found the point (Ray Length) */
    int depth, diffuse, glossy, transmission, transparent;
    /* the pixel footprint at the point is spread x distance (Cycles' compact
     * ray differential: the camera's spread, sp__svm_camera_spread, times
     * the path's length from the camera); <= 0: unknown (then a step of
     * 1e-3 x max(1, |P|)) */
    float spread, distance;
} sp__svm_path;

/* Cycles' compact differential of a camera ray's direction dir (world,
 * unit): the mean length of the change of the normalised direction over one
 * pixel in x and in y.  0 without a camera or for a direction not in front. */
float sp__svm_camera_spread(const sp__svm_camera *cam, sp__v3 dir);

/* The shading point of hit h seen along wo (unit, towards the viewer): N
 * and Ng turned to the viewer's side, the bump step from the position's
 * magnitude.  constants and images as in sp__svm_ctx.  The one place the
 * renderer (and tests/geom_nodes_eval.c) builds a context. */
void sp__svm_ctx_for_hit(const sp__svm_hit *h, sp__v3 wo, const sp__svm_camera *cam,
                         const sp__svm_path *path, const float *constants,
                         const sp__texture *const *images, sp__svm_ctx *c);

/* A tangent-space normal map's normal (outward, world, unit) from the map's
 * value tn in [-1, 1]^3, as Cycles' Normal Map node computes it: in object
 * space from the interpolated (not normalised) MikkTSpace tangent and sign
 * and vertex normal (sp__mesh_tangent_at), then through the normal
 * transform.  (0, 0, 0) without a tangent.  Shared by the VM and the
 * parameter materials' normal textures. */
sp__v3 sp__svm_tangent_space_normal(sp__v3 tangent_obj, float sign, sp__v3 normal_obj,
                                    const sp__xform *to_object, sp__v3 tn);

/* Object Info Random of an object named `name`, as Cycles computes it for a
 * Blender object of that name: hash_uint2(hash_string(name), 0) / 0xFFFFFFFF. */
float sp__svm_object_random(const char *name);

#endif
