/*
 * envmap.h - the world's environment light: an equirectangular HDR image
 * (or a constant colour), evaluated like Cycles' Environment Texture node
 * (Blender 3.4, projection "Equirectangular", interpolation "Linear") and
 * importance-sampled.  Internal (sp__ prefix).
 *
 * Convention (docs/format-scene.md, "Environment maps and textures:
 * conventions"; Cycles intern/cycles/kernel/camera/projection.h,
 * direction_to_equirectangular with range (-2pi, pi, -pi, pi)):
 *
 *   rotation r (degrees, the scene's environment rotation) is applied to the
 *   world direction d as Blender's Mapping node (type Point, Rotation
 *   (0, 0, r)) feeding the Environment Texture's Vector:
 *       m = Rz(r) d = (cos r dx - sin r dy, sin r dx + cos r dy, dz)
 *   then
 *       u = (atan2(m.y, m.x) - pi) / (-2 pi)      (Blender u, to the right)
 *       v = (acos(m.z / |m|) - pi) / (-pi)         (Blender v, UP)
 *   and the image is looked up bilinearly at (u, v) exactly as an Image
 *   Texture (texture.h: v = 0 is the bottom row, repeat in both axes).
 *   So +X (r = 0) is the centre of the image (u = 0.5, v = 0.5), +Y is
 *   u = 0.25, -Y u = 0.75, -X the left/right edge, +Z the top row.  A
 *   positive r turns the lookup direction counter-clockwise (seen from
 *   above), so the picture turns CLOCKWISE: what the unrotated map shows
 *   towards +Y is seen towards +X with r = 90.
 *
 * Importance sampling: a piecewise-constant distribution over the texels
 * (distribution2d.h), weight = luminance (Rec. 709) of the bilinear
 * reconstruction averaged over the texel's cell (the 3x3 neighbourhood with
 * weights 1/8, 3/4, 1/8 per axis, wrapped like the lookup) times sin(theta)
 * of the texel row's centre.  The pdf is therefore > 0 wherever the
 * bilinear radiance is > 0.  Negative, NaN and infinite values weigh 0.
 * Maps whose weights are all 0 (black), zero-size textures and constant
 * environments are sampled uniformly over the sphere (pdf 1 / 4 pi).
 *
 * An envmap is read-only after creation: every function below may be
 * called from several threads at once.
 */
#ifndef SP_ENVMAP_H
#define SP_ENVMAP_H

#include <stddef.h>
#include "synthpipe/status.h"
#include "render/texture.h"
#include "render/vecmath.h"

typedef struct sp__envmap sp__envmap;

/*
 * An environment from an equirectangular texture (borrowed: it must outlive
 * the envmap and not change).  Builds the sampling distribution.  A texture
 * with width or height 0 gives a black environment (uniform sampling).
 * Statuses: SP_ERROR_INVALID_ARGUMENT (NULL tex or out, negative sizes,
 * channels not 1..4 or no texels for a non-empty texture),
 * SP_ERROR_OUT_OF_RANGE (a side of 2^24 texels or more),
 * SP_ERROR_OUT_OF_MEMORY.  On failure *out is NULL and *error (when error is
 * not NULL) an owned message (NULL when out of memory); NULL on success.
 */
sp_status sp__envmap_new(const sp__texture *tex, sp__envmap **out, char **error);

/* A uniform environment of the given radiance (components finite, >= 0;
 * else SP_ERROR_INVALID_ARGUMENT).  Sampled uniformly over the sphere. */
sp_status sp__envmap_new_constant(sp__v3 radiance, sp__envmap **out);

void sp__envmap_free(sp__envmap *e); /* NULL is allowed */

/* Heap bytes held by the envmap itself (not the borrowed texture). */
size_t sp__envmap_bytes(const sp__envmap *e);

/* Radiance arriving from world direction dir (unit), rotation (degrees
 * about +Z, see above) and intensity (a multiplier) applied. */
sp__v3 sp__envmap_eval(const sp__envmap *e, sp__v3 dir, float rotation_deg, float intensity);

/* Importance-sample a direction from two uniform numbers in [0,1): writes
 * the unit world direction and its solid-angle pdf, and returns
 * sp__envmap_eval at that direction.  *pdf is exactly
 * sp__envmap_pdf(e, *dir, rotation_deg); it may be 0 (a direction at a pole,
 * or on the edge of a texel of probability 0): discard such samples. */
sp__v3 sp__envmap_sample(const sp__envmap *e, float u1, float u2, float rotation_deg,
                         float intensity, sp__v3 *dir, float *pdf);

/* The solid-angle density with which sp__envmap_sample picks dir (unit). */
float sp__envmap_pdf(const sp__envmap *e, sp__v3 dir, float rotation_deg);

/* The rotation's cosine and sine, computed once (per frame) for the
 * functions below, which are the same as the ones above with
 * rotation_deg given as sp__envmap_rotation_of(rotation_deg), bit for bit. */
typedef struct sp__envmap_rotation {
    float c, s;
} sp__envmap_rotation;
sp__envmap_rotation sp__envmap_rotation_of(float rotation_deg);
/* sp__envmap_sample with a precomputed rotation. */
sp__v3 sp__envmap_sample_rotated(const sp__envmap *e, float u1, float u2,
                                 const sp__envmap_rotation *r, float intensity, sp__v3 *dir,
                                 float *pdf);
/* sp__envmap_eval and, when pdf is not NULL, sp__envmap_pdf of one direction
 * at once (one (u, v) serves both). */
sp__v3 sp__envmap_eval_pdf(const sp__envmap *e, sp__v3 dir, const sp__envmap_rotation *r,
                           float intensity, float *pdf);

/* The (u, v) in Blender's convention (above) of world direction dir;
 * exposed for tests and for the Blender comparison tools. */
void sp__envmap_direction_to_uv(sp__v3 dir, float rotation_deg, float uv[2]);
/* The inverse: the unit world direction of Blender (u, v). */
sp__v3 sp__envmap_uv_to_direction(const float uv[2], float rotation_deg);

#endif
