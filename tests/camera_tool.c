/*
 * camera_tool - synthpipe/camera.h and synthpipe/kitti.h for
 * tests/test_camera_opencv.py (which compares with OpenCV).
 *
 *   camera_tool project FX FY CX CY SKEW W H    stdin: "X Y Z" per line, a point in
 *       OpenCV camera coordinates (x right, y down, z forward); stdout: "u v uf vf",
 *       sp_camera_project's pixel and the pixel through sp_camera_frustum's matrix
 *       (clip, NDC, viewport), both in synthpipe's convention
 *   camera_tool ground H PITCH ROLL FX FY CX CY SKEW   stdin: "u v" per line; stdout:
 *       "x y z u2 v2": sp_camera_pixel_to_plane (z = 0) of the pose
 *       sp_camera_ground_pose, and sp_camera_world_to_pixel of that point; the first
 *       line is the pose's 16 numbers; pixels above the horizon print "none"
 *   camera_tool kitti CALIB    stdout per camera i: "i fx fy cx cy skew tx ty tz"
 * Numbers are printed with 17 significant digits.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "synthpipe/camera.h"
#include "synthpipe/kitti.h"

static double arg(char **argv, int i) { return strtod(argv[i], NULL); }

int main(int argc, char **argv)
{
    if (argc == 9 && !strcmp(argv[1], "project")) {
        sp_intrinsics k = {arg(argv, 2), arg(argv, 3), arg(argv, 4), arg(argv, 5), arg(argv, 6)};
        unsigned w = (unsigned)atoi(argv[7]), h = (unsigned)atoi(argv[8]);
        double P[16];
        if (sp_camera_frustum(&k, w, h, 0.1, 1000, P) != SP_OK)
            return 2;
        double x, y, z;
        while (scanf("%lf %lf %lf", &x, &y, &z) == 3) {
            double p[3] = {x, -y, -z}, px[2];
            if (sp_camera_project(&k, p, px) != SP_OK)
                return 1;
            double c[4];
            for (int r = 0; r < 4; r++)
                c[r] = P[4 * r] * p[0] + P[4 * r + 1] * p[1] + P[4 * r + 2] * p[2] + P[4 * r + 3];
            double ndx = c[0] / c[3], ndy = c[1] / c[3];
            printf("%.17g %.17g %.17g %.17g\n", px[0], px[1], (ndx + 1) * w / 2,
                   (1 - ndy) * h / 2);
        }
        return 0;
    }
    if (argc == 10 && !strcmp(argv[1], "ground")) {
        double m[16];
        if (sp_camera_ground_pose(arg(argv, 2), arg(argv, 3), arg(argv, 4), m) != SP_OK)
            return 2;
        sp_intrinsics k = {arg(argv, 5), arg(argv, 6), arg(argv, 7), arg(argv, 8), arg(argv, 9)};
        for (int i = 0; i < 16; i++)
            printf("%.17g%c", m[i], i == 15 ? '\n' : ' ');
        double u, v;
        while (scanf("%lf %lf", &u, &v) == 2) {
            double px[2] = {u, v}, g[3], back[2];
            sp_status st = sp_camera_pixel_to_plane(&k, m, px, 0, g, NULL);
            if (st == SP_ERROR_OUT_OF_RANGE) {
                printf("none\n");
                continue;
            }
            if (st != SP_OK || sp_camera_world_to_pixel(&k, m, g, back) != SP_OK)
                return 1;
            printf("%.17g %.17g %.17g %.17g %.17g\n", g[0], g[1], g[2], back[0], back[1]);
        }
        return 0;
    }
    if (argc == 3 && !strcmp(argv[1], "kitti")) {
        sp_diagnostics *d;
        sp_kitti_calib c;
        if (sp_diagnostics_new(&d) != SP_OK)
            return 1;
        sp_status st = sp_kitti_calib_read(argv[2], d, &c);
        for (size_t i = 0; i < sp_diagnostics_count(d); i++)
            fprintf(stderr, "%s:%d: %s\n", sp_diagnostics_file(d, i), sp_diagnostics_line(d, i),
                    sp_diagnostics_message(d, i));
        sp_diagnostics_free(d);
        if (st != SP_OK)
            return 2;
        for (int i = 0; i < 4; i++) {
            sp_intrinsics k;
            double t[3];
            if (sp_kitti_camera(c.P[i], &k, t) != SP_OK)
                return 1;
            printf("%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", i, k.fx, k.fy, k.cx,
                   k.cy, k.skew, t[0], t[1], t[2]);
        }
        return 0;
    }
    fprintf(stderr, "usage: camera_tool project|ground|kitti ... (see the source)\n");
    return 2;
}
