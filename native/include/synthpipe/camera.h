/*
 * synthpipe/camera.h - calibrated pinhole cameras: the calibration matrix K,
 * its OpenGL frustum (the paper's section 4.1), projection and back
 * projection, and a camera standing above a ground plane.
 *
 * These are the formulas the renderer uses for a scene's
 * <camera projection="intrinsics"> (docs/format-scene.md), exposed so that
 * a program can put a rendered object exactly where a real photograph's
 * camera would see it (compositing, docs/format-scene.md#camera).
 *
 * Conventions (docs/format-scene.md):
 *   - pixels: continuous coordinates, origin at the top-left corner of the
 *     image, x right, y down; pixel (i, j) covers [i, i+1) x [j, j+1), so
 *     its centre is (i + 0.5, j + 0.5).  OpenCV puts pixel centres at
 *     integer coordinates: cx = cx_opencv + 0.5, cy = cy_opencv + 0.5, and
 *     every other entry of K is the same (sp_intrinsics_from_opencv);
 *   - camera space is OpenGL's: the camera looks down -Z, +Y up, +X right;
 *     the calibration's (computer-vision) axes are X' = X, Y' = -Y, Z' = -Z:
 *
 *         | fx  skew  cx |      u = (fx X' + skew Y') / Z' + cx
 *     K = |  0   fy   cy |      v = fy Y' / Z' + cy
 *         |  0    0    1 |
 *
 *   - world space: Z up (the ground is z = 0 where there is one), metres;
 *   - matrices: 4x4 doubles, row-major, acting on column vectors
 *     (p_world = M (p, 1)^T), as in scene descriptions.
 *
 * Ownership: plain values in caller-owned memory; no allocation, no state,
 * thread-safe.
 */
#ifndef SYNTHPIPE_CAMERA_H
#define SYNTHPIPE_CAMERA_H

#include <stdint.h>

#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A calibration in synthpipe's pixel convention (above), in pixels. */
typedef struct sp_intrinsics {
    double fx, fy;   /* focal lengths, > 0 */
    double cx, cy;   /* principal point */
    double skew;     /* K[0][1]; 0 for square-pixel cameras */
} sp_intrinsics;

/*
 * sp_intrinsics_from_opencv - K as OpenCV writes it (3x3, row-major,
 * K[2][*] = 0 0 1, pixel centres at integers) into *out.
 * SP_ERROR_INVALID_INPUT when fx or fy is not a finite positive number,
 * any entry is not finite or the last row is not 0 0 1.
 * sp_intrinsics_to_opencv - the inverse.
 */
sp_status sp_intrinsics_from_opencv(const double K[9], sp_intrinsics *out);
sp_status sp_intrinsics_to_opencv(const sp_intrinsics *k, double K[9]);

/*
 * sp_intrinsics_check - SP_OK when k can image a width x height picture:
 * fx, fy finite and > 0, cx, cy, skew finite, width and height > 0;
 * SP_ERROR_INVALID_INPUT otherwise.
 */
sp_status sp_intrinsics_check(const sp_intrinsics *k, uint32_t width, uint32_t height);

/*
 * sp_camera_pose_check - SP_OK when cam_to_world is a rigid pose: finite,
 * its upper 3x3 a rotation (orthonormal within 1e-9), last row 0 0 0 1;
 * SP_ERROR_INVALID_INPUT otherwise.  Every function below that takes a
 * pose checks it so.
 */
sp_status sp_camera_pose_check(const double cam_to_world[16]);

/*
 * sp_camera_frustum - the OpenGL projection matrix P (row-major) of k for a
 * width x height image, with near and far planes n and f (0 < n < f):
 *
 *         | 2fx/W  -2 skew/W  1 - 2cx/W        0        |
 *     P = |   0      2fy/H    2cy/H - 1        0        |
 *         |   0        0     -(f+n)/(f-n)  -2fn/(f-n)   |
 *         |   0        0         -1              0      |
 *
 * that is glFrustum(left, right, bottom, top, n, f) with
 * left = -n cx/fx, right = n (W - cx)/fx, bottom = -n (H - cy)/fy,
 * top = n cy/fy, plus the skew term.  A camera-space point p has clip
 * coordinates c = P (p, 1)^T, normalised device coordinates c.xyz / c.w in
 * [-1, 1]^3 inside the frustum, and pixel
 * u = (ndc.x + 1) W / 2, v = (1 - ndc.y) H / 2: the same as u, v above.
 * SP_ERROR_INVALID_INPUT for a bad k, size or planes.
 */
sp_status sp_camera_frustum(const sp_intrinsics *k, uint32_t width, uint32_t height,
                            double n, double f, double P[16]);

/*
 * sp_camera_project - the pixel (px[0], px[1]) of camera-space point p.
 * SP_ERROR_OUT_OF_RANGE when p is not in front of the camera (-p.z <= 0).
 */
sp_status sp_camera_project(const sp_intrinsics *k, const double p[3], double px[2]);

/*
 * sp_camera_ray - the camera-space direction (unit length) of the ray
 * through pixel px: the inverse of sp_camera_project up to depth.
 */
sp_status sp_camera_ray(const sp_intrinsics *k, const double px[2], double dir[3]);

/*
 * sp_camera_world_to_pixel - the pixel of world point p seen by a camera
 * whose camera-to-world matrix is cam_to_world (rigid: rotation and
 * translation).  SP_ERROR_OUT_OF_RANGE behind the camera.
 */
sp_status sp_camera_world_to_pixel(const sp_intrinsics *k, const double cam_to_world[16],
                                   const double p[3], double px[2]);

/*
 * sp_camera_pixel_to_plane - the world point where the ray through pixel px
 * meets the horizontal plane z = plane_z (the ground), and its distance t
 * along the ray (may be NULL).  SP_ERROR_OUT_OF_RANGE when the ray does not
 * meet the plane in front of the camera (it is parallel to it, or the
 * plane is behind: a pixel above the horizon).
 */
sp_status sp_camera_pixel_to_plane(const sp_intrinsics *k, const double cam_to_world[16],
                                   const double px[2], double plane_z, double out[3],
                                   double *t);

/*
 * sp_camera_ground_pose - the camera-to-world matrix of a camera at height
 * `height` (> 0, metres) above the ground z = 0, at x = y = 0, looking
 * along +Y tilted down by `pitch` degrees (0: level with the horizon,
 * positive: down) and rolled by `roll` degrees about its viewing axis
 * (positive: the camera turns counter-clockwise as seen from behind it,
 * its right side up; the picture then shows the horizon turned clockwise).  The usual description of a photo's ground plane
 * (a KITTI camera: height 1.65 m, pitch about 0).
 * SP_ERROR_INVALID_INPUT for a non-positive or non-finite height, or a
 * pitch outside (-90, 90).
 */
sp_status sp_camera_ground_pose(double height, double pitch, double roll,
                                double cam_to_world[16]);

#ifdef __cplusplus
}
#endif

#endif
