/*
 * test_trajectory.c - background trajectories on the ground
 * (synthpipe/trajectory.h) against exact cases: a level camera at height h
 * sees the ground point (x, y, 0) at pixel (cx + f x / y, cy + f h / y), so
 * lanes drawn from such pixels have known ground positions and headings.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>

#include "synthpipe/camera.h"
#include "synthpipe/trajectory.h"

static const double H = 1.65, F = 721.5377, CX = 610.0593, CY = 173.354;

static sp_intrinsics kitti_k(void)
{
    sp_intrinsics k = {F, F, CX, CY, 0};
    return k;
}

/* The pixel of ground point (x, y, 0) for the level camera. */
static void pixel_of(double x, double y, double *px)
{
    px[0] = CX + F * x / y;
    px[1] = CY + F * H / y;
}

/* A straight lane 1.8 m right of the camera from 5 m to 50 m ahead, drawn
 * with three vertices: positions are equally spaced in metres, not pixels. */
static void straight_lane(void **state)
{
    (void)state;
    sp_intrinsics k = kitti_k();
    double m[16];
    assert_int_equal(sp_camera_ground_pose(H, 0, 0, m), SP_OK);
    double pts[6];
    pixel_of(1.8, 5, pts);
    pixel_of(1.8, 12, pts + 2);
    pixel_of(1.8, 50, pts + 4);
    double len = 0;
    assert_int_equal(sp_trajectory_ground_length(&k, m, pts, 3, 0, &len, NULL), SP_OK);
    assert_true(fabs(len - 45) < 1e-9);
    for (int i = 0; i < 20; i++) {
        double u = i / 20.0, p[3], heading = -1;
        assert_int_equal(sp_trajectory_ground_point(&k, m, pts, 3, 0, u, p, &heading, NULL),
                         SP_OK);
        assert_true(fabs(p[0] - 1.8) < 1e-9);
        assert_true(fabs(p[1] - (5 + 45 * u)) < 1e-9);
        assert_true(p[2] == 0);
        assert_true(fabs(heading - 90) < 1e-9);   /* along +Y: yaw 90 */
    }
    /* the pixel half-way along the image is not half-way along the road */
    double mid[3];
    assert_int_equal(sp_trajectory_ground_point(&k, m, pts, 3, 0, 0.5, mid, NULL, NULL), SP_OK);
    assert_true(fabs(mid[1] - 27.5) < 1e-9);
}

/* Travelling towards the camera (50 m to 5 m) heads along -Y: 270. */
static void oncoming_lane(void **state)
{
    (void)state;
    sp_intrinsics k = kitti_k();
    double m[16];
    assert_int_equal(sp_camera_ground_pose(H, 0, 0, m), SP_OK);
    double pts[4];
    pixel_of(-2, 50, pts);
    pixel_of(-2, 5, pts + 2);
    double p[3], heading;
    assert_int_equal(sp_trajectory_ground_point(&k, m, pts, 2, 0, 0.25, p, &heading, NULL),
                     SP_OK);
    assert_true(fabs(p[0] + 2) < 1e-9);
    assert_true(fabs(p[1] - (50 - 45 * 0.25)) < 1e-9);
    assert_true(fabs(heading - 270) < 1e-9);
}

/* A crossing road: from (-10, 20) to (10, 40), heading atan2(20, 20) = 45;
 * then a bend to (10, 60): heading 90 on the second half (each leg's
 * length: 20 sqrt 2 and 20). */
static void bend(void **state)
{
    (void)state;
    sp_intrinsics k = kitti_k();
    double m[16];
    assert_int_equal(sp_camera_ground_pose(H, 0, 0, m), SP_OK);
    double pts[6];
    pixel_of(-10, 20, pts);
    pixel_of(10, 40, pts + 2);
    pixel_of(10, 60, pts + 4);
    const double l1 = 20 * sqrt(2.0), total = l1 + 20;
    double p[3], heading;
    double u = 0.5 * l1 / total;
    assert_int_equal(sp_trajectory_ground_point(&k, m, pts, 3, 0, u, p, &heading, NULL), SP_OK);
    assert_true(fabs(p[0] - 0) < 1e-9 && fabs(p[1] - 30) < 1e-9);
    assert_true(fabs(heading - 45) < 1e-9);
    u = (l1 + 5) / total;
    assert_int_equal(sp_trajectory_ground_point(&k, m, pts, 3, 0, u, p, &heading, NULL), SP_OK);
    assert_true(fabs(p[0] - 10) < 1e-9 && fabs(p[1] - 45) < 1e-9);
    assert_true(fabs(heading - 90) < 1e-9);
}

/* A pitched camera and a raised plane: against the forward mapping through
 * sp_camera_world_to_pixel. */
static void pitched_camera(void **state)
{
    (void)state;
    sp_intrinsics k = kitti_k();
    double m[16];
    assert_int_equal(sp_camera_ground_pose(2.0, 12, 3, m), SP_OK);
    const double z = 0.3, a[3] = {-1, 6, z}, b[3] = {3, 25, z};
    double pts[4];
    assert_int_equal(sp_camera_world_to_pixel(&k, m, a, pts), SP_OK);
    assert_int_equal(sp_camera_world_to_pixel(&k, m, b, pts + 2), SP_OK);
    double p[3], heading;
    assert_int_equal(sp_trajectory_ground_point(&k, m, pts, 2, z, 0.75, p, &heading, NULL),
                     SP_OK);
    for (int c = 0; c < 2; c++)
        assert_true(fabs(p[c] - (a[c] + 0.75 * (b[c] - a[c]))) < 1e-8);
    assert_true(fabs(p[2] - z) < 1e-12);
    assert_true(fabs(heading - atan2(19, 4) * 180 / 3.14159265358979323846) < 1e-8);
}

static void errors(void **state)
{
    (void)state;
    sp_intrinsics k = kitti_k();
    double m[16];
    assert_int_equal(sp_camera_ground_pose(H, 0, 0, m), SP_OK);
    double pts[6];
    pixel_of(1.8, 5, pts);
    pixel_of(1.8, 50, pts + 2);
    pts[4] = 600;
    pts[5] = CY - 20;   /* above the horizon */
    double p[3] = {7, 7, 7}, heading = 7, len;
    size_t bad = 99;
    assert_int_equal(sp_trajectory_ground_point(&k, m, pts, 3, 0, 0.5, p, &heading, &bad),
                     SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(bad, 2);
    assert_true(p[0] == 7 && heading == 7);
    pts[5] = CY;        /* on the horizon: parallel to the ground */
    bad = 99;
    assert_int_equal(sp_trajectory_ground_length(&k, m, pts, 3, 0, &len, &bad),
                     SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(bad, 2);
    assert_int_equal(sp_trajectory_ground_point(&k, m, pts, 2, 0, 1.0, p, NULL, NULL),
                     SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_trajectory_ground_point(&k, m, pts, 2, 0, -0.1, p, NULL, NULL),
                     SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_trajectory_ground_point(&k, m, pts, 1, 0, 0.1, p, NULL, NULL),
                     SP_ERROR_INVALID_ARGUMENT);
    double same[4] = {pts[0], pts[1], pts[0], pts[1]};
    assert_int_equal(sp_trajectory_ground_point(&k, m, same, 2, 0, 0.1, p, NULL, NULL),
                     SP_ERROR_INVALID_INPUT);
    double nan_pts[4] = {pts[0], NAN, pts[2], pts[3]};
    assert_int_equal(sp_trajectory_ground_length(&k, m, nan_pts, 2, 0, &len, NULL),
                     SP_ERROR_INVALID_ARGUMENT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(straight_lane), cmocka_unit_test(oncoming_lane),
        cmocka_unit_test(bend),          cmocka_unit_test(pitched_camera),
        cmocka_unit_test(errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
