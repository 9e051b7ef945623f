/*
 * synthpipe/kitti.h - the KITTI object benchmark's calibration and label
 * files (Geiger et al., "Are we ready for autonomous driving?", 2012; the
 * devkit's readme), read so that a folder of a real dataset can become
 * backgrounds with their cameras and existing labels.
 *
 * Calibration (calib/NNNNNN.txt): one "KEY: v1 v2 ..." line per matrix,
 * P0..P3 (3x4 rectified projections of cameras 0-3), R0_rect (3x3),
 * Tr_velo_to_cam and Tr_imu_to_velo (3x4).  The raw recordings' names
 * P_rect_00..P_rect_03 and R_rect_00 (calib_cam_to_cam.txt) are read as
 * P0..P3 and R0_rect; other keys are ignored.  P0..P3 are required.
 *
 * Labels (label_2/NNNNNN.txt): one object per line, 15 fields (16 with a
 * score): type truncated occluded alpha left top right bottom height width
 * length x y z rotation_y [score]: the 2-D box in pixels of the left colour
 * image (KITTI's pixel convention: centres at integers), dimensions in
 * metres, location (bottom centre of the 3-D box) in camera 0's rectified
 * coordinates (x right, y down, z forward), angles in radians.
 *
 * Errors: "file:line: what is wrong" in diag, SP_ERROR_INVALID_INPUT; a
 * file that cannot be read: SP_ERROR_IO.  Numbers are read in the C locale.
 * Ownership: sp_kitti_calib is a plain value; the label array of
 * sp_kitti_labels_read is owned by the caller and freed with
 * sp_kitti_labels_free.
 */
#ifndef SYNTHPIPE_KITTI_H
#define SYNTHPIPE_KITTI_H

#include <stddef.h>

#include "synthpipe/camera.h"
#include "synthpipe/status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sp_kitti_calib {
    double P[4][12];           /* P0..P3, row-major 3x4 */
    double R0_rect[9];         /* row-major 3x3; identity when absent */
    double Tr_velo_to_cam[12]; /* row-major 3x4; valid when has_velo */
    int has_R0_rect, has_velo;
} sp_kitti_calib;

sp_status sp_kitti_calib_read(const char *path, sp_diagnostics *diag, sp_kitti_calib *out);

/*
 * sp_kitti_camera - a rectified projection P = K [I | t] (3x4, row-major)
 * split into its calibration, converted to synthpipe's pixel convention
 * (cx = P[0][2] + 0.5, cy = P[1][2] + 0.5, skew = P[0][1]), and the
 * translation t = K^-1 P[:, 3] of camera 0's rectified frame into this
 * camera's (for P2 of KITTI: about (0.06, 0, 0) metres).
 * SP_ERROR_INVALID_INPUT when P is not of that form (P[1][0], P[2][0],
 * P[2][1] not 0, P[2][2] not 1, or a focal length not positive).
 */
sp_status sp_kitti_camera(const double P[12], sp_intrinsics *k, double t[3]);

typedef struct sp_kitti_label {
    char type[32];             /* Car, Van, Truck, Pedestrian, ..., DontCare */
    double truncated;          /* 0 (not) .. 1 (fully); -1 unknown (DontCare) */
    int occluded;              /* 0 visible, 1 partly, 2 largely, 3 unknown; -1 (DontCare) */
    double alpha;              /* observation angle, [-pi, pi] */
    double box[4];             /* left, top, right, bottom */
    double dimensions[3];      /* height, width, length */
    double location[3];        /* x, y, z */
    double rotation_y;         /* [-pi, pi] */
    double score;              /* detections only */
    int has_score;
    int line;                  /* line in the file */
} sp_kitti_label;

sp_status sp_kitti_labels_read(const char *path, sp_diagnostics *diag, sp_kitti_label **out,
                               size_t *count);
void sp_kitti_labels_free(sp_kitti_label *labels);

#ifdef __cplusplus
}
#endif

#endif
