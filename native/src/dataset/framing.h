/*
 * framing.h - how much of each object a camera sees, estimated from the
 * objects' oriented boxes (docs/format-scenario.md#aim-and-framing).  The
 * dataset library has no ray tracer: rays through a regular grid over each
 * box's projection are intersected with all the boxes (a ray-cast z-buffer
 * of boxes).  An estimate for choosing cameras; the exact labels are
 * computed when rendering.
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

/* Rays per box: a GRID x GRID grid over the box's projected bounding
 * rectangle (clipped to the image overscanned by one image size on every
 * side; the whole overscanned image when a corner is behind the camera). */
enum { SP__FRAME_GRID = 16 };

/* For each box i (all of boxes[0..n) occlude each other), over the rays of
 * its own grid:
 *   visible[i] = rays in the frame whose first hit is box i / rays that hit box i
 *   inside[i]  = rays in the frame that hit box i / rays that hit box i
 * (0 when no ray hits it, e.g. behind the camera).  A ray through pixel
 * (x, y) (continuous coordinates, origin top-left; an occluder is tested
 * by the rays through its own rectangle only) has the camera-space
 * direction ((x - cx - skew*(y - cy)/fy) / fx, -(y - cy) / fy, -1); in the
 * frame: 0 <= x < width, 0 <= y < height.  The fractions are of the box's
 * projected area within the overscanned image, so an object more than one
 * image size beyond the frame counts as less truncated than it is. */
void sp__frame_visibility(const sp__frame_camera *cam, const sp__box *boxes, size_t n,
                          double *visible, double *inside);

#endif
