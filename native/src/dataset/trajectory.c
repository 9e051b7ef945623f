/*
 * trajectory.c - background trajectories on the ground (synthpipe/trajectory.h).
 */
#include "synthpipe/trajectory.h"

#include <math.h>

/* Vertex i of the polyline on the plane. */
static sp_status ground_vertex(const sp_intrinsics *k, const double m[16], const double *points,
                               size_t i, double plane_z, double g[3], size_t *bad_point)
{
    const double px[2] = {points[2 * i], points[2 * i + 1]};
    if (!isfinite(px[0]) || !isfinite(px[1]))
        return SP_ERROR_INVALID_ARGUMENT;
    sp_status st = sp_camera_pixel_to_plane(k, m, px, plane_z, g, NULL);
    if (st == SP_ERROR_OUT_OF_RANGE && bad_point)
        *bad_point = i;
    return st;
}

sp_status sp_trajectory_ground_length(const sp_intrinsics *k, const double cam_to_world[16],
                                      const double *points, size_t point_count,
                                      double plane_z, double *length, size_t *bad_point)
{
    if (!k || !cam_to_world || !points || !length || point_count < 2 || !isfinite(plane_z))
        return SP_ERROR_INVALID_ARGUMENT;
    double prev[3], total = 0;
    for (size_t i = 0; i < point_count; i++) {
        double g[3];
        sp_status st = ground_vertex(k, cam_to_world, points, i, plane_z, g, bad_point);
        if (st != SP_OK)
            return st;
        if (i)
            total += hypot(g[0] - prev[0], g[1] - prev[1]);
        prev[0] = g[0];
        prev[1] = g[1];
        prev[2] = g[2];
    }
    if (!(total > 0) || !isfinite(total))
        return SP_ERROR_INVALID_INPUT;
    *length = total;
    return SP_OK;
}

sp_status sp_trajectory_ground_point(const sp_intrinsics *k, const double cam_to_world[16],
                                     const double *points, size_t point_count,
                                     double plane_z, double u, double out[3],
                                     double *heading, size_t *bad_point)
{
    if (!out || !(u >= 0 && u < 1))
        return SP_ERROR_INVALID_ARGUMENT;
    double total;
    sp_status st = sp_trajectory_ground_length(k, cam_to_world, points, point_count, plane_z,
                                               &total, bad_point);
    if (st != SP_OK)
        return st;
    const double target = u * total;
    double a[3], b[3], run = 0;
    ground_vertex(k, cam_to_world, points, 0, plane_z, a, NULL);
    /* the segment holding target: the last one with length when rounding
     * carries target past the end */
    double best_a[3] = {0}, best_b[3] = {0}, best_len = 0, best_start = 0;
    for (size_t i = 1; i < point_count; i++) {
        ground_vertex(k, cam_to_world, points, i, plane_z, b, NULL);
        double len = hypot(b[0] - a[0], b[1] - a[1]);
        if (len > 0) {
            for (int c = 0; c < 3; c++) {
                best_a[c] = a[c];
                best_b[c] = b[c];
            }
            best_len = len;
            best_start = run;
            if (target < run + len)
                break;
        }
        run += len;
        for (int c = 0; c < 3; c++)
            a[c] = b[c];
    }
    double t = (target - best_start) / best_len;
    if (t < 0)
        t = 0;
    if (t > 1)
        t = 1;
    for (int c = 0; c < 3; c++)
        out[c] = best_a[c] + t * (best_b[c] - best_a[c]);
    out[2] = plane_z;
    if (heading) {
        double h = atan2(best_b[1] - best_a[1], best_b[0] - best_a[0]) * (180.0 / 3.14159265358979323846);
        if (h < 0)
            h += 360.0;
        if (h >= 360.0)
            h = 0;
        *heading = h;
    }
    return SP_OK;
}
