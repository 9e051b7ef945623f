/*
 * test_planes.c - planes of a depth map (synthpipe/planes.h) on a
 * synthetic RGB-D background whose planes are known exactly: a room seen by
 * a camera 1.5 m above the floor, pitched down 20 degrees, with a floor
 * (z = 0), a back wall (y = 5), a side wall (x = -2) and a table top
 * (z = 0.75), depth with 3 mm Gaussian noise and 1 % outlier pixels.  Every
 * plane is recovered within 1 degree and 1 cm (issue 12's acceptance), of
 * the right kind; points chosen on a plane lie on it and inside its area;
 * the result is the same on a second run; bad input is refused.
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
#include "synthpipe/planes.h"

#define W 320
#define H 240

typedef struct truth {
    double n[3], d;          /* n . p + d = 0 */
    sp_plane_kind kind;
    const char *name;
} truth;

static const truth planes_true[] = {
    {{0, 0, 1}, 0, SP_PLANE_HORIZONTAL, "floor"},
    {{0, -1, 0}, 5, SP_PLANE_VERTICAL, "back wall"},
    {{1, 0, 0}, 2, SP_PLANE_VERTICAL, "side wall"},
    {{0, 0, 1}, -0.75, SP_PLANE_HORIZONTAL, "table top"},
};

static uint64_t rng = 88172645463325252ull;
static double uniform(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}
static double gauss(void)
{
    double u = uniform(), v = uniform();
    return sqrt(-2 * log(u > 1e-300 ? u : 1e-300)) * cos(2 * 3.14159265358979323846 * v);
}

/* The depth (along the view axis) of the nearest of the room's surfaces. */
static void render(const sp_intrinsics *k, const double m[16], float *depth)
{
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            double px[2] = {i + 0.5, j + 0.5}, dc[3];
            sp_camera_ray(k, px, dc);
            double d[3], o[3] = {m[3], m[7], m[11]};
            for (int r = 0; r < 3; r++)
                d[r] = m[4 * r] * dc[0] + m[4 * r + 1] * dc[1] + m[4 * r + 2] * dc[2];
            double best = INFINITY;
            for (size_t s = 0; s < sizeof planes_true / sizeof *planes_true; s++) {
                const truth *t = &planes_true[s];
                double nd = t->n[0] * d[0] + t->n[1] * d[1] + t->n[2] * d[2];
                if (fabs(nd) < 1e-12)
                    continue;
                double tt = -(t->n[0] * o[0] + t->n[1] * o[1] + t->n[2] * o[2] + t->d) / nd;
                if (!(tt > 0))
                    continue;
                double p[3] = {o[0] + tt * d[0], o[1] + tt * d[1], o[2] + tt * d[2]};
                int inside = s == 3 ? fabs(p[0]) <= 0.6 && p[1] >= 2 && p[1] <= 3
                             : s == 0 ? p[0] >= -2 && p[1] <= 5
                             : s == 1 ? p[0] >= -2 && p[2] >= 0
                                      : p[1] <= 5 && p[2] >= 0;
                if (inside && tt < best)
                    best = tt;
            }
            double z = isfinite(best) ? best * -dc[2] : 0;
            if (z > 0) {
                z += 0.003 * gauss();
                if (uniform() < 0.01)
                    z = 0.5 + 8 * uniform();   /* outliers */
            }
            depth[j * W + i] = (float)z;
        }
}

static sp_plane *planes;
static size_t count;
static float depth[W * H];
static sp_intrinsics k = {250, 250, 160, 120, 0};
static double m[16];

static int setup(void **state)
{
    (void)state;
    if (sp_camera_ground_pose(1.5, 20, 0, m) != SP_OK)
        return -1;
    m[3] = 0.3;   /* a little off the room's axis */
    render(&k, m, depth);
    sp_plane_options o = SP_PLANE_OPTIONS_DEFAULT;
    o.min_points = 150;
    return sp_depth_planes(depth, W, H, &k, m, &o, &planes, &count) == SP_OK ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    sp_planes_free(planes, count);
    return 0;
}

static void recovers_every_plane(void **state)
{
    (void)state;
    assert_true(count >= 4);
    for (size_t s = 0; s < sizeof planes_true / sizeof *planes_true; s++) {
        const truth *t = &planes_true[s];
        int found = 0;
        for (size_t i = 0; i < count && !found; i++) {
            const sp_plane *p = sp_planes_get(planes, count, i);
            double n[3], d;
            sp_plane_equation(p, n, &d);
            double c = n[0] * t->n[0] + n[1] * t->n[1] + n[2] * t->n[2];
            double sign = c < 0 ? -1 : 1;
            double angle = acos(fmin(1, fabs(c))) * 180 / 3.14159265358979323846;
            double off = fabs(sign * d - t->d);
            if (angle < 1 && off < 0.01) {
                found = 1;
                printf("%-10s angle %.3f deg, offset %.2f mm, %zu points, %.2f m^2\n", t->name,
                       angle, off * 1000, sp_plane_point_count(p), sp_plane_area(p));
                assert_int_equal(sp_plane_kind_of(p), t->kind);
                if (t->kind == SP_PLANE_HORIZONTAL)
                    assert_true(n[2] > 0);
            }
        }
        if (!found)
            fail_msg("the %s was not recovered within 1 degree and 1 cm", t->name);
    }
}

static void points_on_planes(void **state)
{
    (void)state;
    for (size_t i = 0; i < count; i++) {
        const sp_plane *p = sp_planes_get(planes, count, i);
        double n[3], d;
        sp_plane_equation(p, n, &d);
        for (int s = 0; s < 64; s++) {
            double q[3];
            assert_int_equal(sp_plane_point(p, (s + 0.5) / 64, fmod(s * 0.618034, 1), q),
                             SP_OK);
            assert_true(fabs(n[0] * q[0] + n[1] * q[1] + n[2] * q[2] + d) < 1e-9);
            /* inside the room's surfaces (a cell's size beyond their edges) */
            assert_true(q[0] >= -2.05 && q[1] <= 5.05 && q[2] >= -0.05);
        }
        double q[3];
        assert_int_equal(sp_plane_point(p, 1.0, 0.5, q), SP_ERROR_OUT_OF_RANGE);
    }
}

static void deterministic(void **state)
{
    (void)state;
    sp_plane_options o = SP_PLANE_OPTIONS_DEFAULT;
    o.min_points = 150;
    sp_plane *again;
    size_t n;
    assert_int_equal(sp_depth_planes(depth, W, H, &k, m, &o, &again, &n), SP_OK);
    assert_int_equal(n, count);
    for (size_t i = 0; i < n; i++) {
        double a[3], b[3], da, db;
        sp_plane_equation(sp_planes_get(planes, count, i), a, &da);
        sp_plane_equation(sp_planes_get(again, n, i), b, &db);
        assert_memory_equal(a, b, sizeof a);
        assert_true(da == db);
        assert_int_equal(sp_plane_point_count(sp_planes_get(again, n, i)),
                         sp_plane_point_count(sp_planes_get(planes, count, i)));
    }
    sp_planes_free(again, n);
}

static void bad_input(void **state)
{
    (void)state;
    sp_plane *p;
    size_t n;
    sp_intrinsics bad = {0, 250, 160, 120, 0};
    assert_int_equal(sp_depth_planes(depth, W, H, &bad, m, NULL, &p, &n), SP_ERROR_INVALID_INPUT);
    double skewed[16];
    memcpy(skewed, m, sizeof m);
    skewed[0] = 3;
    assert_int_equal(sp_depth_planes(depth, W, H, &k, skewed, NULL, &p, &n),
                     SP_ERROR_INVALID_INPUT);
    sp_plane_options o = SP_PLANE_OPTIONS_DEFAULT;
    o.voxel = 0;
    assert_int_equal(sp_depth_planes(depth, W, H, &k, m, &o, &p, &n), SP_ERROR_INVALID_INPUT);
    o = (sp_plane_options)SP_PLANE_OPTIONS_DEFAULT;
    o.struct_size = 3;
    assert_int_equal(sp_depth_planes(depth, W, H, &k, m, &o, &p, &n),
                     SP_ERROR_INVALID_ARGUMENT);
    /* no valid depth at all: no plane */
    static float none[W * H];
    assert_int_equal(sp_depth_planes(none, W, H, &k, m, NULL, &p, &n), SP_OK);
    assert_int_equal(n, 0);
    sp_planes_free(p, n);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(recovers_every_plane),
        cmocka_unit_test(points_on_planes),
        cmocka_unit_test(deterministic),
        cmocka_unit_test(bad_input),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
