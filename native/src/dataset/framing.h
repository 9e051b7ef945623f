/*
 * framing.h - how much of each object a camera sees, estimated from the
 * objects' oriented boxes (docs/format-scenario.md#aim-and-framing).  The
 * dataset library has no ray tracer: rays through a regular grid of the
 * image, overscanned by one image size on every side, are intersected with
 * the boxes (a z-buffer of boxes).  An estimate for choosing cameras; the
 * exact labels are computed when rendering.
 */
#ifndef SP_FRAMING_H
#define SP_FRAMING_H

#include <stddef.h>
#include <stdint.h>

#include "dataset/placement.h"

/* A camera as in the scene file: camera-to-world (row-major, -Z forward,
 * +Y up) and a pinhole K in pixels of a width x height image. */
typedef struct sp__frame_camera {
    double m[16];
    double fx, fy, cx, cy, skew;
    uint32_t width, height;
} sp__frame_camera;

/* The grid: GX x GY rays over the overscanned image (3 width x 3 height),
 * the frame itself getting GX/3 x GY/3 of them. */
enum { SP__FRAME_GX = 96, SP__FRAME_GY = 72 };

/* For each box i (all of boxes[0..n) occlude each other):
 *   visible[i] = rays of the frame whose first hit is box i
 *                / rays of the overscanned grid that hit box i
 *   inside[i]  = rays of the frame that hit box i / rays that hit box i
 * (0 when no ray hits it, e.g. behind the camera).  A ray through pixel
 * (x, y) (continuous coordinates, origin top-left) has the camera-space
 * direction ((x - cx - skew*(y - cy)/fy) / fx, -(y - cy) / fy, -1).  Rays
 * outside the grid cells a box's projected corners span (plus one) skip it;
 * a box with a corner behind the camera is tested by every ray. */
void sp__frame_visibility(const sp__frame_camera *cam, const sp__box *boxes, size_t n,
                          double *visible, double *inside);

#endif
