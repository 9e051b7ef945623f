/*
 * test_camera.c - synthpipe/camera.h and synthpipe/kitti.h on their own:
 * bad calibrations and poses refused, the frustum's entries, the ground
 * pose's axes (pitch down, roll right side up), OpenCV conversion round
 * trip, KITTI calibration and label files read, and their mistakes reported
 * as file:line.  The projections are checked against OpenCV in
 * tests/test_camera_opencv.py.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "synthpipe/camera.h"
#include "synthpipe/kitti.h"
#include "testutil.h"

static void bad_calibrations_refused(void **state)
{
    (void)state;
    double P[16], px[2], m[16];
    const sp_intrinsics good = {500, 500, 320, 240, 0};
    const sp_intrinsics bad[] = {{0, 500, 320, 240, 0}, {500, -1, 320, 240, 0},
                                 {NAN, 500, 320, 240, 0}, {500, 500, INFINITY, 240, 0}};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        assert_int_equal(sp_intrinsics_check(&bad[i], 640, 480), SP_ERROR_INVALID_INPUT);
        assert_int_equal(sp_camera_frustum(&bad[i], 640, 480, 0.1, 100, P),
                         SP_ERROR_INVALID_INPUT);
    }
    assert_int_equal(sp_intrinsics_check(&good, 0, 480), SP_ERROR_INVALID_INPUT);
    assert_int_equal(sp_camera_frustum(&good, 640, 480, 0, 100, P), SP_ERROR_INVALID_INPUT);
    assert_int_equal(sp_camera_frustum(&good, 640, 480, 2, 1, P), SP_ERROR_INVALID_INPUT);
    const double behind[3] = {0, 0, 1};
    assert_int_equal(sp_camera_project(&good, behind, px), SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(sp_camera_ground_pose(0, 0, 0, m), SP_ERROR_INVALID_INPUT);
    assert_int_equal(sp_camera_ground_pose(1.6, 90, 0, m), SP_ERROR_INVALID_INPUT);
    double K[9] = {500, 0, 319.5, 0, 500, 239.5, 0, 0, 2};
    sp_intrinsics k;
    assert_int_equal(sp_intrinsics_from_opencv(K, &k), SP_ERROR_INVALID_INPUT);
    assert_int_equal(sp_camera_project(NULL, behind, px), SP_ERROR_INVALID_ARGUMENT);
}

static void frustum_entries(void **state)
{
    (void)state;
    const sp_intrinsics k = {721.5377, 700.25, 610.0593, 173.354, 3.5};
    double P[16];
    assert_int_equal(sp_camera_frustum(&k, 1242, 375, 0.5, 200, P), SP_OK);
    const double W = 1242, H = 375, n = 0.5, f = 200;
    const double want[16] = {2 * k.fx / W, -2 * k.skew / W, 1 - 2 * k.cx / W, 0,
                             0, 2 * k.fy / H, 2 * k.cy / H - 1, 0,
                             0, 0, -(f + n) / (f - n), -2 * f * n / (f - n),
                             0, 0, -1, 0};
    for (int i = 0; i < 16; i++)
        assert_true(fabs(P[i] - want[i]) <= 1e-15 * fmax(1, fabs(want[i])));
    /* a point on the near plane has NDC z = -1, on the far plane +1 */
    const double zs[2] = {-n, -f};
    for (int j = 0; j < 2; j++) {
        double cz = P[10] * zs[j] + P[11], cw = P[14] * zs[j];
        assert_true(fabs(cz / cw - (j ? 1 : -1)) < 1e-12);
    }
}

static void opencv_round_trip(void **state)
{
    (void)state;
    const double K[9] = {721.5377, 0.25, 609.5593, 0, 721.5377, 172.854, 0, 0, 1};
    sp_intrinsics k;
    double back[9];
    assert_int_equal(sp_intrinsics_from_opencv(K, &k), SP_OK);
    assert_true(k.cx == 610.0593 && k.cy == 173.354 && k.skew == 0.25);
    assert_int_equal(sp_intrinsics_to_opencv(&k, back), SP_OK);
    for (int i = 0; i < 9; i++)
        assert_true(fabs(back[i] - K[i]) < 1e-12);
    /* sp_camera_ray inverts sp_camera_project */
    const double p[3] = {1.5, -0.7, -9.0};
    double px[2], d[3];
    assert_int_equal(sp_camera_project(&k, p, px), SP_OK);
    assert_int_equal(sp_camera_ray(&k, px, d), SP_OK);
    double s = p[2] / d[2];
    for (int i = 0; i < 3; i++)
        assert_true(fabs(d[i] * s - p[i]) < 1e-12);
}

static void ground_pose_axes(void **state)
{
    (void)state;
    double m[16];
    /* level: looks along +Y, up is +Z, at the height */
    assert_int_equal(sp_camera_ground_pose(1.65, 0, 0, m), SP_OK);
    assert_true(m[11] == 1.65 && m[3] == 0 && m[7] == 0);
    assert_true(fabs(-m[6] - 1) < 1e-15 && fabs(m[9] - 1) < 1e-15);   /* -Z = +Y, up = +Z */
    /* pitch down 10 degrees: the view direction points below the horizon */
    assert_int_equal(sp_camera_ground_pose(1.65, 10, 0, m), SP_OK);
    assert_true(-m[10] < 0 && fabs(-m[10] + sin(10 * 3.14159265358979323846 / 180)) < 1e-12);
    /* roll +10 degrees: the camera's right side goes up */
    assert_int_equal(sp_camera_ground_pose(1.65, 0, 10, m), SP_OK);
    assert_true(m[8] > 0 && fabs(m[8] - sin(10 * 3.14159265358979323846 / 180)) < 1e-12);
    /* a pixel above the horizon does not meet the ground */
    const sp_intrinsics k = {500, 500, 320, 240, 0};
    assert_int_equal(sp_camera_ground_pose(1.65, 0, 0, m), SP_OK);
    double out[3], t;
    const double sky[2] = {320, 100}, road[2] = {320, 400};
    assert_int_equal(sp_camera_pixel_to_plane(&k, m, sky, 0, out, &t), SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(sp_camera_pixel_to_plane(&k, m, road, 0, out, &t), SP_OK);
    /* 160 px below the centre at f = 500: the ground at distance 1.65 * 500 / 160 */
    assert_true(fabs(out[1] - 1.65 * 500 / 160) < 1e-12 && out[2] == 0 && t > 0);
    double notrigid[16];
    memcpy(notrigid, m, sizeof m);
    notrigid[0] = 2;
    assert_int_equal(sp_camera_pixel_to_plane(&k, notrigid, road, 0, out, &t),
                     SP_ERROR_INVALID_INPUT);
}

/* KITTI files: write text into a temporary folder, read it back. */
static char *dir;
static int setup(void **state)
{
    (void)state;
    dir = tu_mkdtemp();
    return dir ? 0 : -1;
}
static int teardown(void **state)
{
    (void)state;
    tu_rmtree(dir);
    free(dir);
    return 0;
}

static char *write_tmp(const char *name, const char *text)
{
    size_t n = strlen(dir) + strlen(name) + 2;
    char *p = malloc(n);
    snprintf(p, n, "%s/%s", dir, name);
    assert_int_equal(tu_write(p, text), 0);
    return p;
}

static const char *CALIB =
    "P0: 7.215377e+02 0 6.095593e+02 0 0 7.215377e+02 1.72854e+02 0 0 0 1 0\n"
    "P1: 7.215377e+02 0 6.095593e+02 -3.875744e+02 0 7.215377e+02 1.72854e+02 0 0 0 1 0\n"
    "P2: 7.215377e+02 0 6.095593e+02 4.485728e+01 0 7.215377e+02 1.72854e+02 2.163791e-01 "
    "0 0 1 2.745884e-03\n"
    "P3: 7.215377e+02 0 6.095593e+02 -3.395242e+02 0 7.215377e+02 1.72854e+02 2.199936e+00 "
    "0 0 1 2.729905e-03\n"
    "R0_rect: 9.999239e-01 9.837760e-03 -7.445048e-03 -9.869795e-03 9.999421e-01 "
    "-4.278459e-03 7.402527e-03 4.351614e-03 9.999631e-01\r\n"
    "Tr_velo_to_cam: 7.533745e-03 -9.999714e-01 -6.166020e-04 -4.069766e-03 1.480249e-02 "
    "7.280733e-04 -9.998902e-01 -7.631618e-02 9.998621e-01 7.523790e-03 1.480755e-02 "
    "-2.717806e-01\n"
    "Tr_imu_to_velo: 1 0 0 0 0 1 0 0 0 0 1 0\n";

static void kitti_calib_read(void **state)
{
    (void)state;
    char *p = write_tmp("calib.txt", CALIB);
    sp_diagnostics *d;
    sp_kitti_calib c;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    assert_int_equal(sp_kitti_calib_read(p, d, &c), SP_OK);
    assert_int_equal(sp_diagnostics_count(d), 0);
    assert_true(c.P[2][3] == 44.85728 && c.has_R0_rect && c.has_velo);
    assert_true(c.R0_rect[8] == 9.999631e-01 && c.Tr_velo_to_cam[11] == -2.717806e-01);
    sp_intrinsics k;
    double t[3];
    assert_int_equal(sp_kitti_camera(c.P[2], &k, t), SP_OK);
    assert_true(k.fx == 721.5377 && k.cx == 609.5593 + 0.5);
    assert_true(fabs(t[2] - 2.745884e-03) < 1e-15 && t[0] > 0.05 && t[0] < 0.07);
    sp_diagnostics_free(d);
    free(p);
}

/* Each broken file: the status, and the line the first message names. */
static void kitti_calib_mistakes(void **state)
{
    (void)state;
    static const struct { const char *text; int line; const char *words; } cases[] = {
        {"P0: 1 0 0 0 0 1 0 0 0 0 1 0\nP1: 1 0 0 0 0 1 0 0 0 0 1\n", 2, "expected 12 numbers"},
        {"P0: 1 0 0 0 0 1 0 0 0 0 1 0\nP1: 1 0 0 0 0 1 0 0 0 0 1 x\n", 2, "expected 12"},
        {"P0: 1 0 0 0 0 1 0 0 0 0 1 0\nP0: 1 0 0 0 0 1 0 0 0 0 1 0\n", 2, "twice"},
        {"P0: 1 0 0 0 0 1 0 0 0 0 1 0\nnonsense here\n", 2, "KEY: numbers"},
        {"P0: 1 0 0 0 0 1 0 0 0 0 1 0\nP1: 1 0 0 0 0 1 0 0 0 0 1 0\n"
         "P2: 1 0 0 0 0 1 0 0 0 0 1 0\n", 0, "no P3"},
        {"P0: 0 0 0 0 0 1 0 0 0 0 1 0\nP1: 1 0 0 0 0 1 0 0 0 0 1 0\n"
         "P2: 1 0 0 0 0 1 0 0 0 0 1 0\nP3: 1 0 0 0 0 1 0 0 0 0 1 0\n", 0, "P0 is not"},
        {"R0_rect: 1 0 0 0 1 0 0 0 1 5\n", 1, "expected 9"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        char *p = write_tmp("bad.txt", cases[i].text);
        sp_diagnostics *d;
        sp_kitti_calib c;
        assert_int_equal(sp_diagnostics_new(&d), SP_OK);
        assert_int_equal(sp_kitti_calib_read(p, d, &c), SP_ERROR_INVALID_INPUT);
        assert_true(sp_diagnostics_count(d) >= 1);
        assert_int_equal(sp_diagnostics_line(d, 0), cases[i].line);
        assert_string_equal(sp_diagnostics_file(d, 0), p);
        if (!strstr(sp_diagnostics_message(d, 0), cases[i].words))
            fail_msg("case %zu: '%s' lacks '%s'", i, sp_diagnostics_message(d, 0),
                     cases[i].words);
        sp_diagnostics_free(d);
        free(p);
    }
    sp_diagnostics *d;
    sp_kitti_calib c;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    assert_int_equal(sp_kitti_calib_read("/nonexistent/calib.txt", d, &c), SP_ERROR_IO);
    sp_diagnostics_free(d);
}

static void kitti_labels(void **state)
{
    (void)state;
    /* a label file as the devkit ships them (DontCare: truncated and occluded -1) */
    char *p = write_tmp("000001.txt",
                        "Pedestrian 0.00 0 -0.20 712.40 143.00 810.73 307.92 1.89 0.48 1.20 "
                        "1.84 1.47 8.41 0.01\n"
                        "\n"
                        "Car 0.50 2 1.5 0 10 20 30 1.5 1.6 3.9 -3 1.7 20 -1.57 0.93\n"
                        "DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 "
                        "-1000 -1000 -10\n");
    sp_diagnostics *d;
    sp_kitti_label *l = NULL;
    size_t n = 0;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    assert_int_equal(sp_kitti_labels_read(p, d, &l, &n), SP_OK);
    assert_int_equal(n, 3);
    assert_string_equal(l[0].type, "Pedestrian");
    assert_string_equal(l[2].type, "DontCare");
    assert_true(l[2].truncated == -1 && l[2].occluded == -1);
    assert_true(l[0].box[2] == 810.73 && l[0].dimensions[0] == 1.89 && l[0].rotation_y == 0.01);
    assert_int_equal(l[0].has_score, 0);
    assert_int_equal(l[1].occluded, 2);
    assert_true(l[1].has_score && l[1].score == 0.93 && l[1].line == 3);
    sp_kitti_labels_free(l);
    sp_diagnostics_free(d);
    free(p);
    /* mistakes: the line named */
    static const struct { const char *text; int line; const char *words; } bad[] = {
        {"Car 0 0 0 0 0 1 1 1 1 1 0 0 5\n", 1, "expected 15 fields"},
        {"Car 0 0 0 0 0 1 1 1 1 1 0 0 5 0\nCar 0 7 0 0 0 1 1 1 1 1 0 0 5 0\n", 2, "occluded"},
        {"Car 1.5 0 0 0 0 1 1 1 1 1 0 0 5 0\n", 1, "truncated"},
        {"Car 0 0 0 9 0 1 1 1 1 1 0 0 5 0\n", 1, "left <= right"},
        {"Car 0 0 0 0 0 1 1 1 one 1 0 0 5 0\n", 1, "not a number"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        p = write_tmp("bad.txt", bad[i].text);
        assert_int_equal(sp_diagnostics_new(&d), SP_OK);
        l = NULL;
        assert_int_equal(sp_kitti_labels_read(p, d, &l, &n), SP_ERROR_INVALID_INPUT);
        assert_null(l);
        assert_int_equal(sp_diagnostics_line(d, 0), bad[i].line);
        if (!strstr(sp_diagnostics_message(d, 0), bad[i].words))
            fail_msg("case %zu: '%s' lacks '%s'", i, sp_diagnostics_message(d, 0), bad[i].words);
        sp_diagnostics_free(d);
        free(p);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(bad_calibrations_refused),
        cmocka_unit_test(frustum_entries),
        cmocka_unit_test(opencv_round_trip),
        cmocka_unit_test(ground_pose_axes),
        cmocka_unit_test(kitti_calib_read),
        cmocka_unit_test(kitti_calib_mistakes),
        cmocka_unit_test(kitti_labels),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
