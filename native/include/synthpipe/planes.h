/*
 * synthpipe/planes.h - planes of a depth map (the paper's section 4.2.1):
 * where objects can stand (horizontal planes: floors, table tops) or hang
 * (vertical planes: walls) in a real RGB-D photograph.
 *
 * sp_depth_planes() follows the usual point-cloud pipeline:
 *   1. back-projection: every pixel centre (i + 0.5, j + 0.5) with a valid
 *      depth (finite, > 0, the distance along the view axis in metres after
 *      `depth_scale`) through the camera K (synthpipe/camera.h) into world
 *      space (cam_to_world; Z up);
 *   2. voxel downsampling: one point per occupied cube of side `voxel`
 *      (the mean of its points);
 *   3. statistical outlier removal: a point whose mean distance to its
 *      `neighbours` nearest neighbours exceeds the mean of that quantity
 *      over all points by more than `outlier_ratio` standard deviations is
 *      dropped;
 *   4. normals: the smallest principal axis of each point's neighbours;
 *   5. planes by RANSAC, largest first: `iterations` candidate planes
 *      through three points drawn from a hash of (seed, plane, iteration),
 *      inliers within `distance` whose normals agree within
 *      `normal_angle` degrees, the best refitted by least squares; kept
 *      when it has at least `min_points` points, its inliers removed, until
 *      `max_planes` or too few points remain.
 * Deterministic: the same inputs give the same planes on every machine and
 * thread count (no threads; no libc random numbers).
 *
 * A plane's points (after downsampling) define where on it something may
 * be put: sp_plane_point() maps two coordinates in [0, 1) onto its occupied
 * area, uniformly by area, so a sample's coordinates choose a position.
 *
 * Ownership: sp_depth_planes() allocates the plane list (sp_planes_free);
 * inputs are the caller's and are not kept.
 */
#ifndef SYNTHPIPE_PLANES_H
#define SYNTHPIPE_PLANES_H

#include <stddef.h>
#include <stdint.h>

#include "synthpipe/camera.h"
#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum sp_plane_kind {
    SP_PLANE_OTHER = 0,
    SP_PLANE_HORIZONTAL = 1,   /* normal within `level_angle` of +Z: stand on it */
    SP_PLANE_VERTICAL = 2      /* normal within `level_angle` of horizontal: hang on it */
} sp_plane_kind;

/* Options: size-tagged like every option struct (struct_size =
 * sizeof(sp_plane_options); a smaller, older size takes the defaults for the
 * fields it lacks; NULL options: all defaults).  Lengths in metres, angles
 * in degrees. */
typedef struct sp_plane_options {
    size_t struct_size;
    double depth_scale;      /* metres per stored depth unit: 1 */
    double voxel;            /* 0.02 */
    uint32_t neighbours;     /* 16 */
    double outlier_ratio;    /* 2 */
    double distance;         /* inlier distance: 0.02 */
    double normal_angle;     /* 20 */
    uint32_t iterations;     /* 400 */
    uint32_t min_points;     /* 200 (downsampled points) */
    uint32_t max_planes;     /* 8 */
    double level_angle;      /* 10 */
    uint64_t seed;           /* 0 */
} sp_plane_options;

#define SP_PLANE_OPTIONS_DEFAULT                                                   \
    {sizeof(sp_plane_options), 1.0, 0.02, 16, 2.0, 0.02, 20.0, 400, 200, 8, 10.0, 0}

typedef struct sp_plane sp_plane;

/*
 * sp_depth_planes - the planes of a width x height depth map (row-major,
 * top row first; NaN, inf or <= 0: no depth) seen by camera k at
 * cam_to_world.  On success *planes (owned) holds *count planes, largest
 * first (possibly none).  SP_ERROR_INVALID_INPUT for a bad camera, pose or
 * option.
 */
sp_status sp_depth_planes(const float *depth, uint32_t width, uint32_t height,
                          const sp_intrinsics *k, const double cam_to_world[16],
                          const sp_plane_options *options, sp_plane **planes, size_t *count);

/* The i-th plane of a list (NULL past the end). */
const sp_plane *sp_planes_get(const sp_plane *planes, size_t count, size_t i);
void sp_planes_free(sp_plane *planes, size_t count);

/* The plane n . p + d = 0 (n unit; horizontal planes have n.z > 0, others
 * face the camera). */
void sp_plane_equation(const sp_plane *plane, double normal[3], double *d);
sp_plane_kind sp_plane_kind_of(const sp_plane *plane);
size_t sp_plane_point_count(const sp_plane *plane);       /* inliers, downsampled */
void sp_plane_centroid(const sp_plane *plane, double out[3]);
/* The occupied area: cells of side `voxel` holding inliers, in m^2. */
double sp_plane_area(const sp_plane *plane);

/*
 * sp_plane_point - the point of the plane's occupied area for (u, v) in
 * [0, 1)^2: u picks an occupied cell (uniformly: every cell has the same
 * area) and, with v, a position inside it; the point lies on the plane.
 */
sp_status sp_plane_point(const sp_plane *plane, double u, double v, double out[3]);

#ifdef __cplusplus
}
#endif

#endif
