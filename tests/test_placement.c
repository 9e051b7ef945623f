/* test_placement.c - the geometry of native/src/dataset/placement.h:
 * oriented-box overlap against an independent polygon-clipping oracle,
 * regions (containment and area-uniformity), resting heights, the rejection
 * sequence and the placement of many instances. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "dataset/framing.h"
#include "dataset/placement.h"
#include "testutil.h"

/* a small deterministic generator for the tests themselves */
static uint64_t rng_state = 12345;
static double rnd(void)
{
    rng_state = rng_state * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(rng_state >> 11) / 9007199254740992.0;
}
static double rnd_in(double a, double b) { return a + (b - a) * rnd(); }

static double footprint_overlap(const double *A, const double *B)
{
    return tu_convex_overlap(A, 4, B, 4);
}

/* The footprint (ccw) and z range of the box of lo..hi under a yaw-only
 * matrix, grown by g/2 on every side. */
static void footprint(const double lo[3], const double hi[3], const double m[16], double g,
                      double fp[8], double z[2])
{
    const double c[4][2] = {{lo[0] - g / 2, lo[1] - g / 2}, {hi[0] + g / 2, lo[1] - g / 2},
                            {hi[0] + g / 2, hi[1] + g / 2}, {lo[0] - g / 2, hi[1] + g / 2}};
    double s = hypot(m[0], m[4]);
    for (int k = 0; k < 4; k++) {
        fp[2 * k] = m[0] * c[k][0] + m[1] * c[k][1] + m[3];
        fp[2 * k + 1] = m[4] * c[k][0] + m[5] * c[k][1] + m[7];
    }
    /* the gap is in world units: grow the footprint by g/2 after scaling */
    (void)s;
    z[0] = m[10] * lo[2] + m[11] - g / 2;
    z[1] = m[10] * hi[2] + m[11] + g / 2;
}

static void random_bounds(double lo[3], double hi[3])
{
    for (int i = 0; i < 3; i++) {
        double c = rnd_in(-0.3, 0.3), h = rnd_in(0.05, 0.8);
        lo[i] = c - h;
        hi[i] = c + h;
    }
}

static void test_box_overlap_yaw_oracle(void **state)
{
    (void)state;
    int disagreements = 0, overlaps = 0;
    for (int k = 0; k < 20000; k++) {
        double lo1[3], hi1[3], lo2[3], hi2[3], m1[16], m2[16];
        random_bounds(lo1, hi1);
        random_bounds(lo2, hi2);
        /* unit scale: the oracle grows the local footprint by g/2 */
        sp__pose_matrix(rnd_in(0, 360), 0, 0, 1, rnd_in(-1.5, 1.5), rnd_in(-1.5, 1.5),
                        rnd_in(-1, 1), m1);
        sp__pose_matrix(rnd_in(0, 360), 0, 0, 1, rnd_in(-1.5, 1.5), rnd_in(-1.5, 1.5),
                        rnd_in(-1, 1), m2);
        double g = (k % 3 == 0) ? rnd_in(0, 0.3) : 0;
        sp__box a, b;
        sp__box_from_bounds(lo1, hi1, m1, &a);
        sp__box_from_bounds(lo2, hi2, m2, &b);
        double fa[8], fb[8], za[2], zb[2];
        footprint(lo1, hi1, m1, g, fa, za);
        footprint(lo2, hi2, m2, g, fb, zb);
        double area = footprint_overlap(fa, fb);
        double zo = fmin(za[1], zb[1]) - fmax(za[0], zb[0]);
        /* decide only when the oracle is clear of rounding */
        int oracle;
        if (area > 1e-9 && zo > 1e-9)
            oracle = 1;
        else if (area <= 0 || zo < -1e-9)
            oracle = 0;
        else
            continue;
        int got = sp__box_overlap(&a, &b, g);
        overlaps += oracle;
        disagreements += got != oracle;
    }
    assert_int_equal(disagreements, 0);
    assert_true(overlaps > 2000 && overlaps < 18000);
}

static int inside_box(const sp__box *b, const double p[3])
{
    for (int i = 0; i < 3; i++) {
        double d = (p[0] - b->c[0]) * b->axis[i][0] + (p[1] - b->c[1]) * b->axis[i][1] +
                   (p[2] - b->c[2]) * b->axis[i][2];
        if (fabs(d) > b->e[i])
            return 0;
    }
    return 1;
}

/* General rotations: whenever the test separates two boxes, no point of one
 * (sampled densely) lies in the other; whenever a sampled point lies in
 * both, the test reports an overlap. */
static void test_box_overlap_general(void **state)
{
    (void)state;
    int seen_both = 0;
    for (int k = 0; k < 3000; k++) {
        double lo1[3], hi1[3], lo2[3], hi2[3], m1[16], m2[16];
        random_bounds(lo1, hi1);
        random_bounds(lo2, hi2);
        sp__pose_matrix(rnd_in(0, 360), rnd_in(-90, 90), rnd_in(-180, 180), rnd_in(0.5, 2),
                        rnd_in(-1, 1), rnd_in(-1, 1), rnd_in(-1, 1), m1);
        sp__pose_matrix(rnd_in(0, 360), rnd_in(-90, 90), rnd_in(-180, 180), rnd_in(0.5, 2),
                        rnd_in(-1, 1), rnd_in(-1, 1), rnd_in(-1, 1), m2);
        sp__box a, b;
        sp__box_from_bounds(lo1, hi1, m1, &a);
        sp__box_from_bounds(lo2, hi2, m2, &b);
        int got = sp__box_overlap(&a, &b, 0);
        assert_int_equal(got, sp__box_overlap(&b, &a, 0));
        int common = 0;
        for (int q = 0; q < 400 && !common; q++) {
            double p[3];
            for (int i = 0; i < 3; i++)
                p[i] = a.c[i];
            for (int j = 0; j < 3; j++) {
                double w = rnd_in(-1, 1) * a.e[j];
                for (int i = 0; i < 3; i++)
                    p[i] += w * a.axis[j][i];
            }
            common = inside_box(&b, p);
        }
        if (common) {
            seen_both++;
            assert_int_equal(got, 1);
        }
    }
    assert_true(seen_both > 300);
}

static void test_box_touching(void **state)
{
    (void)state;
    double lo[3] = {-0.5, -0.5, 0}, hi[3] = {0.5, 0.5, 1}, m1[16], m2[16];
    sp__pose_matrix(0, 0, 0, 1, 0, 0, 0, m1);
    sp__pose_matrix(0, 0, 0, 1, 1, 0, 0, m2);  /* faces touch at x = 0.5 */
    sp__box a, b;
    sp__box_from_bounds(lo, hi, m1, &a);
    sp__box_from_bounds(lo, hi, m2, &b);
    assert_int_equal(sp__box_overlap(&a, &b, 0), 0);
    assert_int_equal(sp__box_overlap(&a, &b, 0.01), 1);
    sp__pose_matrix(0, 0, 0, 1, 0, 0, 1, m2);  /* stacked: touch at z = 1 */
    sp__box_from_bounds(lo, hi, m2, &b);
    assert_int_equal(sp__box_overlap(&a, &b, 0), 0);
    sp__pose_matrix(45, 0, 0, 1, 1.2, 0, 0, m2);  /* a corner 0.707 from the centre */
    sp__box_from_bounds(lo, hi, m2, &b);
    assert_int_equal(sp__box_overlap(&a, &b, 0), 1);
    sp__pose_matrix(45, 0, 0, 1, 1.25, 0, 0, m2);
    sp__box_from_bounds(lo, hi, m2, &b);
    assert_int_equal(sp__box_overlap(&a, &b, 0), 0);
}

static void test_lowest_z(void **state)
{
    (void)state;
    double lo[3] = {-1, -0.5, -0.25}, hi[3] = {1, 0.5, 0.75}, m[16];
    sp__pose_matrix(30, 0, 0, 2, 5, 5, 5, m);
    assert_true(fabs(sp__lowest_z(lo, hi, m) - (-0.5)) < 1e-12);
    /* pitched 90 degrees: local +Z turns to +X, local -X goes down */
    sp__pose_matrix(0, 90, 0, 1, 0, 0, 0, m);
    assert_true(fabs(sp__lowest_z(lo, hi, m) - (-1)) < 1e-12);
    /* rolled 45 degrees: the lowest of the y/z corners */
    sp__pose_matrix(0, 0, 45, 1, 0, 0, 0, m);
    double c = cos(SP__PI_D / 4), s = sin(SP__PI_D / 4);
    double want = fmin(fmin(s * -0.5 + c * -0.25, s * 0.5 + c * -0.25),
                       fmin(s * -0.5 + c * 0.75, s * 0.5 + c * 0.75));
    assert_true(fabs(sp__lowest_z(lo, hi, m) - want) < 1e-12);
}

static double *pts(const double *v, size_t n)
{
    double *r = malloc(n * sizeof *r);
    assert_non_null(r);
    memcpy(r, v, n * sizeof *r);
    return r;
}

/* Every point of every region is inside it, and the points are uniform by
 * area: the fraction in a sub-part matches its area (binomial, 5 sigma). */
static void check_fraction(int hits, int n, double p)
{
    double sd = sqrt(n * p * (1 - p));
    if (fabs(hits - n * p) > 5 * sd + 1)
        fail_msg("%d of %d, expected %.1f (sd %.1f)", hits, n, n * p, sd);
}

static void test_regions(void **state)
{
    (void)state;
    const int N = 20000;
    double xy[2], h;
    /* rectangle: the left quarter */
    sp__region r = {.kind = SP__REGION_RECT, .min = {-2, 1}, .max = {2, 3}};
    assert_null(sp__region_prepare(&r));
    int hits = 0;
    for (int k = 0; k < N; k++) {
        sp__region_point(&r, rnd(), rnd(), xy, &h);
        assert_true(sp__region_contains(&r, xy, 0));
        hits += xy[0] < -1;
    }
    check_fraction(hits, N, 0.25);
    sp__region_free(&r);
    /* annulus 1..2: inside radius 1.5 is (2.25 - 1) / (4 - 1) of the area */
    sp__region d = {.kind = SP__REGION_DISK, .center = {1, -1}, .radius = 2, .inner = 1};
    assert_null(sp__region_prepare(&d));
    hits = 0;
    for (int k = 0; k < N; k++) {
        sp__region_point(&d, rnd(), rnd(), xy, &h);
        assert_true(sp__region_contains(&d, xy, 1e-12));
        double rr = hypot(xy[0] - 1, xy[1] + 1);
        assert_true(rr >= 1 - 1e-12 && rr <= 2 + 1e-12);
        hits += rr < 1.5;
    }
    check_fraction(hits, N, 1.25 / 3);
    sp__region_free(&d);
    /* an L-shaped (non-convex) polygon, clockwise: the area of x > 1 is 1 of 3 */
    const double L[] = {0, 0, 0, 2, 1, 2, 1, 1, 2, 1, 2, 0};
    sp__region p = {.kind = SP__REGION_POLYGON, .pts = pts(L, 12), .npts = 6};
    assert_null(sp__region_prepare(&p));
    assert_true(fabs(p.area - 3) < 1e-12);
    hits = 0;
    for (int k = 0; k < N; k++) {
        sp__region_point(&p, rnd(), rnd(), xy, &h);
        assert_true(sp__region_contains(&p, xy, 1e-9));
        assert_false(xy[0] > 1 + 1e-9 && xy[1] > 1 + 1e-9);  /* the notch */
        hits += xy[0] > 1;
    }
    check_fraction(hits, N, 1.0 / 3);
    sp__region_free(&p);
    /* a polyline: heading along each segment, within half the width */
    const double P[] = {0, 0, 4, 0, 4, 2};
    sp__region l = {.kind = SP__REGION_POLYLINE, .pts = pts(P, 6), .npts = 3, .width = 0.5};
    assert_null(sp__region_prepare(&l));
    assert_true(fabs(l.area - 6) < 1e-12);
    hits = 0;
    for (int k = 0; k < N; k++) {
        sp__region_point(&l, rnd(), rnd(), xy, &h);
        assert_true(sp__region_contains(&l, xy, 1e-9));
        if (xy[0] < 3.7) {
            assert_true(fabs(h) < 1e-12);
            assert_true(fabs(xy[1]) <= 0.25 + 1e-12);
        }
        if (xy[1] > 0.3)
            assert_true(fabs(h - 90) < 1e-12);
        hits += h > 45;
    }
    check_fraction(hits, N, 2.0 / 6);
    sp__region_free(&l);
}

static void test_bad_regions(void **state)
{
    (void)state;
    const double two[] = {0, 0, 1, 0};
    sp__region p = {.kind = SP__REGION_POLYGON, .pts = pts(two, 4), .npts = 2};
    assert_string_equal(sp__region_prepare(&p), "a polygon needs at least 3 points");
    sp__region_free(&p);
    const double bow[] = {0, 0, 1, 1, 1, 0, 0, 1};  /* a bow tie */
    p = (sp__region){.kind = SP__REGION_POLYGON, .pts = pts(bow, 8), .npts = 4};
    assert_non_null(strstr(sp__region_prepare(&p), "cross"));
    sp__region_free(&p);
    const double flat[] = {0, 0, 1, 0, 2, 0};
    p = (sp__region){.kind = SP__REGION_POLYGON, .pts = pts(flat, 6), .npts = 3};
    assert_non_null(sp__region_prepare(&p));
    sp__region_free(&p);
    sp__region r = {.kind = SP__REGION_RECT, .min = {1, 0}, .max = {0, 1}};
    assert_non_null(sp__region_prepare(&r));
    sp__region d = {.kind = SP__REGION_DISK, .radius = 1, .inner = 1};
    assert_non_null(sp__region_prepare(&d));
    const double one[] = {0, 0};
    sp__region l = {.kind = SP__REGION_POLYLINE, .pts = pts(one, 2), .npts = 1};
    assert_non_null(sp__region_prepare(&l));
    sp__region_free(&l);
}

static void test_rejection_sequence(void **state)
{
    (void)state;
    double a = sp__rejection_u(7, 100, 3, 1, 0);
    assert_true(a == sp__rejection_u(7, 100, 3, 1, 0));
    assert_true(a != sp__rejection_u(7, 101, 3, 1, 0));
    assert_true(a != sp__rejection_u(7, 100, 4, 1, 0));
    assert_true(a != sp__rejection_u(7, 100, 3, 2, 0));
    assert_true(a != sp__rejection_u(7, 100, 3, 1, 1));
    assert_true(a != sp__rejection_u(8, 100, 3, 1, 0));
    double sum = 0;
    for (uint32_t k = 1; k <= 10000; k++) {
        double u = sp__rejection_u(1, k, 1, k % 7 + 1, k & 1);
        assert_true(u >= 0 && u < 1);
        assert_true(u * 4294967296.0 == floor(u * 4294967296.0));
        sum += u;
    }
    assert_true(fabs(sum / 10000 - 0.5) < 0.01);
}

/* Many boxes in a small rectangle: the placed ones never overlap (polygon
 * oracle), stand on the ground, lie in the region, and the same input gives
 * bit-identical matrices. */
static void test_place_many(void **state)
{
    (void)state;
    sp__region r = {.kind = SP__REGION_RECT, .min = {-2, -2}, .max = {2, 2}};
    assert_null(sp__region_prepare(&r));
    enum { N = 12 };
    sp__place_item items[N], again[N];
    int total_failed = 0;
    for (uint64_t point = 0; point < 300; point++) {
        memset(items, 0, sizeof items);
        for (int i = 0; i < N; i++) {
            sp__place_item *it = &items[i];
            it->mode = SP__PLACE_REGION;
            it->present = 1;
            it->slot = (uint32_t)i + 1;
            random_bounds(it->lo, it->hi);
            it->region = &r;
            it->yaw = rnd_in(0, 360);
            it->scale = 1;
            it->rest = 1;
            it->spacing = 0.05;
            it->s = rnd();
            it->t = rnd();
            it->max_attempts = 20;
        }
        memcpy(again, items, sizeof items);
        size_t placed = 0, placed2 = 0;
        assert_int_equal(sp__place_all(items, N, 3, point, &placed), SP_OK);
        assert_int_equal(sp__place_all(again, N, 3, point, &placed2), SP_OK);
        assert_int_equal(placed, placed2);
        assert_memory_equal(items, again, sizeof items);
        size_t count = 0;
        for (int i = 0; i < N; i++) {
            if (!items[i].placed) {
                assert_int_equal(items[i].fail, SP__PLACE_OVERLAP);
                assert_int_equal(items[i].attempts, 20);
                total_failed++;
                continue;
            }
            count++;
            const double *m = items[i].matrix;
            double c[2] = {m[3], m[7]};
            assert_true(sp__region_contains(&r, c, 0));
            assert_true(fabs(sp__lowest_z(items[i].lo, items[i].hi, m) + m[11]) < 1e-12);
            for (int j = 0; j < i; j++) {
                if (!items[j].placed)
                    continue;
                double fa[8], fb[8], za[2], zb[2];
                footprint(items[i].lo, items[i].hi, m, 0.05, fa, za);
                footprint(items[j].lo, items[j].hi, items[j].matrix, 0.05, fb, zb);
                double area = footprint_overlap(fa, fb);
                if (area > 1e-9)
                    fail_msg("point %llu: instances %d and %d overlap (%g m^2)",
                             (unsigned long long)point, j + 1, i + 1, area);
            }
        }
        assert_int_equal(count, placed);
    }
    assert_true(total_failed > 0);  /* the rectangle is crowded */
    sp__region_free(&r);
}

/* A table (fixed) with a top surface; cups on it stand at the top's height
 * inside the top's rectangle, turned with the table. */
static void test_place_on_support(void **state)
{
    (void)state;
    sp__surface top = {.min = {-0.6, -0.4}, .max = {0.6, 0.4}, .z = 0.75};
    sp__place_item it[4];
    memset(it, 0, sizeof it);
    it[0].mode = SP__PLACE_FIXED;
    it[0].present = 1;
    it[0].slot = 1;
    double tlo[3] = {-0.6, -0.4, 0}, thi[3] = {0.6, 0.4, 0.75};
    memcpy(it[0].lo, tlo, sizeof tlo);
    memcpy(it[0].hi, thi, sizeof thi);
    sp__pose_matrix(90, 0, 0, 1, 3, 1, 0, it[0].matrix);
    it[0].surfaces = &top;
    it[0].surface_count = 1;
    size_t sup = 0;
    for (int k = 1; k < 4; k++) {
        it[k].mode = SP__PLACE_SUPPORT;
        it[k].present = 1;
        it[k].slot = (uint32_t)k + 1;
        double lo[3] = {-0.05, -0.05, -0.05}, hi[3] = {0.05, 0.05, 0.1};
        memcpy(it[k].lo, lo, sizeof lo);
        memcpy(it[k].hi, hi, sizeof hi);
        it[k].supports = &sup;
        it[k].support_count = 1;
        it[k].scale = 1;
        it[k].rest = 1;
        it[k].s = 0.25 * k;
        it[k].t = 0.5;
        it[k].max_attempts = 8;
    }
    size_t placed;
    assert_int_equal(sp__place_all(it, 4, 0, 0, &placed), SP_OK);
    assert_int_equal(placed, 4);
    for (int k = 1; k < 4; k++) {
        assert_int_equal(it[k].on, 0);
        const double *m = it[k].matrix;
        assert_true(fabs(m[11] - 0.8) < 1e-12);  /* 0.75 + 0.05 */
        /* the table is turned by 90 degrees: its x extent runs along y */
        assert_true(fabs(m[3] - 3) <= 0.4 + 1e-12);
        assert_true(fabs(m[7] - 1) <= 0.6 + 1e-12);
    }
    /* without the table, there is nothing to stand on */
    it[0].present = 0;
    assert_int_equal(sp__place_all(it, 4, 0, 0, &placed), SP_OK);
    assert_int_equal(placed, 0);
    assert_int_equal(it[1].fail, SP__PLACE_NO_SUPPORT);
}

/* The framing estimate on constructed views: a camera at the origin looking
 * down -Z (identity camera-to-world), 90 degrees of horizontal field. */
static void test_framing(void **state)
{
    (void)state;
    sp__frame_camera cam = {.fx = 100, .fy = 100, .cx = 100, .cy = 75, .width = 200,
                            .height = 150};
    sp__pose_matrix(0, 0, 0, 1, 0, 0, 0, cam.m);
    double lo[3] = {-0.5, -0.5, -0.5}, hi[3] = {0.5, 0.5, 0.5}, m[16];
    sp__box b[3];
    double vis[3], ins[3];
    /* one cube well inside the frame: all visible */
    sp__pose_matrix(0, 0, 0, 1, 0, 0, -5, m);
    sp__box_from_bounds(lo, hi, m, &b[0]);
    sp__frame_visibility(&cam, b, 1, vis, ins);
    assert_true(vis[0] == 1 && ins[0] == 1);
    /* a second, nearer cube covering its left half (x < 0 seen from the
     * camera): about half of the far one is visible */
    sp__pose_matrix(0, 0, 0, 1, -0.25, 0, -2.5, m);
    double lo2[3] = {-0.25, -1, -0.1}, hi2[3] = {0.25, 1, 0.1};
    sp__box_from_bounds(lo2, hi2, m, &b[1]);
    sp__frame_visibility(&cam, b, 2, vis, ins);
    assert_true(fabs(vis[0] - 0.5) < 0.12);
    assert_true(vis[1] == 1 && ins[0] == 1);
    /* a cube whose centre is on the right edge of the image: half inside */
    sp__pose_matrix(0, 0, 0, 1, 5, 0, -5, m);
    sp__box_from_bounds(lo, hi, m, &b[2]);
    sp__frame_visibility(&cam, b + 2, 1, vis, ins);
    assert_true(fabs(ins[0] - 0.5) < 0.12 && fabs(vis[0] - ins[0]) < 1e-12);
    /* behind the camera: nothing */
    sp__pose_matrix(0, 0, 0, 1, 0, 0, 5, m);
    sp__box_from_bounds(lo, hi, m, &b[2]);
    sp__frame_visibility(&cam, b + 2, 1, vis, ins);
    assert_true(vis[0] == 0 && ins[0] == 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box_overlap_yaw_oracle),
        cmocka_unit_test(test_box_overlap_general),
        cmocka_unit_test(test_box_touching),
        cmocka_unit_test(test_lowest_z),
        cmocka_unit_test(test_regions),
        cmocka_unit_test(test_bad_regions),
        cmocka_unit_test(test_rejection_sequence),
        cmocka_unit_test(test_place_many),
        cmocka_unit_test(test_place_on_support),
        cmocka_unit_test(test_framing),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
