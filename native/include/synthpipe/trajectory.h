/*
 * synthpipe/trajectory.h - a trajectory marked on a background photo (a
 * pixel polyline: a lane, a path; docs/format-database.md#backgrounds)
 * mapped onto the ground, and a position and heading along it (the paper's
 * section 4: objects moving along the photo's lanes).
 *
 * Every vertex goes through sp_camera_pixel_to_plane (synthpipe/camera.h)
 * onto the plane z = plane_z; a straight segment between two pixels is a
 * straight segment on the plane (a pinhole maps lines to lines), so the
 * ground polyline through the mapped vertices is exact.  Positions are
 * taken by arc length on the ground, not in pixels: u = 0.5 is half-way
 * along the road in metres, however foreshortened the photo shows it.
 *
 * Heading: the direction of travel (from the first point towards the
 * last), in degrees in [0, 360), counter-clockwise about +Z seen from
 * above, 0 along world +X, 90 along +Y: the convention of an object's
 * `yaw` in a scenario (docs/format-scenario.md, Rz(yaw) turns +X towards
 * +Y).  So an object given yaw = heading has its model's +X axis along the
 * direction of travel; a model whose front is its +X axis drives forward
 * (for a model built facing another axis, add that axis's angle: -Y front:
 * heading + 90).
 *
 * Ownership: plain values in caller-owned memory; no allocation, no state,
 * thread-safe.
 */
#ifndef SYNTHPIPE_TRAJECTORY_H
#define SYNTHPIPE_TRAJECTORY_H

#include <stddef.h>

#include "synthpipe/camera.h"
#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * sp_trajectory_ground_length - the length in metres of the ground
 * polyline of points (u0 v0 u1 v1 ...: point_count >= 2 pixels) seen by
 * camera k at cam_to_world, on the plane z = plane_z.
 * sp_trajectory_ground_point - the point out (world, on the plane) at arc
 * length fraction u in [0, 1) of that polyline, and the heading (degrees,
 * above; may be NULL) of the segment it is on.
 *
 * Errors: SP_ERROR_INVALID_ARGUMENT for NULL pointers, fewer than two
 * points, a non-finite coordinate or u outside [0, 1);
 * SP_ERROR_OUT_OF_RANGE when a point does not reach the ground (above the
 * horizon, or on it), its index then in *bad_point (may be NULL);
 * SP_ERROR_INVALID_INPUT when the polyline has no length on the ground
 * (every point maps to the same place).  Outputs are untouched on error.
 */
sp_status sp_trajectory_ground_length(const sp_intrinsics *k, const double cam_to_world[16],
                                      const double *points, size_t point_count,
                                      double plane_z, double *length, size_t *bad_point);
sp_status sp_trajectory_ground_point(const sp_intrinsics *k, const double cam_to_world[16],
                                     const double *points, size_t point_count,
                                     double plane_z, double u, double out[3],
                                     double *heading, size_t *bad_point);

#ifdef __cplusplus
}
#endif

#endif
