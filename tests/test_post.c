/*
 * test_post.c - the image processing stage (native/src/post/): kernels
 * integrate to 1, defocus grows with |depth - focus|, the noise follows its
 * model (mean and variance per intensity within 2 %) and is a pure function
 * of (seed, pixel), the lens models invert, warps never invent label values,
 * and the photometric effects leave the passes alone.  The lens models are
 * checked against OpenCV in tests/post_opencv.py.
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

#include "post/blur.h"
#include "post/lens.h"
#include "post/post.h"
#include "post/sensor.h"

static void gaussian_kernel_sums_to_one(void **state)
{
    (void)state;
    float w[2 * SP__BLUR_MAX_RADIUS + 1];
    const double sigmas[] = {0.3, 0.5, 1.0, 1.7, 4.0, 12.5, 40.0};
    for (size_t i = 0; i < sizeof sigmas / sizeof *sigmas; i++) {
        int r = sp__gaussian_kernel(sigmas[i], w);
        assert_int_equal(r, (int)ceil(3 * sigmas[i]));
        double sum = 0;
        for (int k = 0; k <= 2 * r; k++) {
            sum += w[k];
            assert_true(w[k] == w[2 * r - k]);   /* symmetric */
        }
        assert_true(fabs(sum - 1.0) < 1e-6);
    }
}

static void motion_kernel_sums_to_one(void **state)
{
    (void)state;
    const double lengths[] = {0, 1, 2.5, 7, 20.3};
    const double angles[] = {0, 30, 45, 90, 137, -60};
    for (size_t i = 0; i < 5; i++)
        for (size_t j = 0; j < 6; j++) {
            float *k;
            int r = sp__motion_kernel(lengths[i], angles[j], &k);
            assert_true(r >= 1);
            int size = 2 * r + 1;
            double sum = 0, mx = 0, my = 0;
            for (int y = 0; y < size; y++)
                for (int x = 0; x < size; x++) {
                    double v = k[y * size + x];
                    assert_true(v >= 0);
                    sum += v;
                    mx += v * (x - r);
                    my += v * (y - r);
                }
            assert_true(fabs(sum - 1.0) < 1e-5);
            /* centred on the pixel */
            assert_true(fabs(mx) < 1e-4 && fabs(my) < 1e-4);
            free(k);
        }
    float *k;
    assert_int_equal(sp__motion_kernel(1e6, 0, &k), -1);
}

/* Blurring a constant image keeps it; blurring an impulse keeps its energy. */
static void blurs_preserve_energy(void **state)
{
    (void)state;
    const uint32_t w = 64, h = 48;
    float *src = calloc((size_t)w * h * 4, sizeof *src), *out = malloc((size_t)w * h * 4 * sizeof *out);
    float *depth = malloc((size_t)w * h * sizeof *depth);
    for (size_t p = 0; p < (size_t)w * h; p++)
        depth[p] = 1.0f + (float)(p % 7);
    size_t centre = ((size_t)(h / 2) * w + w / 2) * 4;
    src[centre] = 1.0f;
    for (int pass = 0; pass < 3; pass++) {
        sp_status st = pass == 0   ? sp__blur_gaussian(src, out, w, h, 4, 0, 0, 2.5)
                       : pass == 1 ? sp__blur_motion(src, out, w, h, 4, 9.0, 30.0)
                                   : sp__blur_gaussian(src, out, w, h, 4, 0, 1, 4.0);
        assert_int_equal(st, SP_OK);
        double sum = 0;
        for (size_t p = 0; p < (size_t)w * h; p++)
            sum += out[4 * p];
        assert_true(fabs(sum - 1.0) < 1e-4);
    }
    /* defocus: a constant image stays constant (weights normalised) */
    for (size_t p = 0; p < (size_t)w * h * 4; p++)
        src[p] = 0.25f;
    assert_int_equal(sp__blur_defocus(src, depth, out, w, h, 4, 3.0, 6.0), SP_OK);
    for (size_t p = 0; p < (size_t)w * h * 4; p++)
        assert_true(fabs(out[p] - 0.25f) < 1e-6);
    free(src);
    free(out);
    free(depth);
}

static void defocus_grows_with_distance_from_focus(void **state)
{
    (void)state;
    const double focus = 4.0, rinf = 8.0;
    assert_true(sp__defocus_radius(focus, focus, rinf) == 0.0);
    double prev = 0;
    for (double d = focus; d < 1000; d *= 1.3) {   /* behind the focus plane */
        double r = sp__defocus_radius(d, focus, rinf);
        assert_true(r >= prev);
        assert_true(r <= rinf);
        prev = r;
    }
    prev = 0;
    for (double d = focus; d > 0.5; d /= 1.2) {    /* in front of it */
        double r = sp__defocus_radius(d, focus, rinf);
        assert_true(r >= prev);
        prev = r;
    }
    assert_true(sp__defocus_radius(INFINITY, focus, rinf) == rinf);
    assert_true(sp__defocus_radius(0, focus, rinf) == rinf);   /* no surface */

    /* an edge blurs more the farther its depth is from the focus */
    const uint32_t w = 64, h = 8;
    float *src = malloc((size_t)w * h * 4 * sizeof *src), *out = malloc((size_t)w * h * 4 * sizeof *out);
    float *depth = malloc((size_t)w * h * sizeof *depth);
    double width_prev = -1;
    const double depths[] = {4.0, 5.0, 8.0, 30.0};
    for (int t = 0; t < 4; t++) {
        for (uint32_t y = 0; y < h; y++)
            for (uint32_t x = 0; x < w; x++) {
                for (int c = 0; c < 4; c++)
                    src[((size_t)y * w + x) * 4 + c] = x < w / 2 ? 0.0f : 1.0f;
                depth[(size_t)y * w + x] = (float)depths[t];
            }
        assert_int_equal(sp__blur_defocus(src, depth, out, w, h, 4, focus, rinf), SP_OK);
        /* edge width: pixels of row 4 strictly between 0.02 and 0.98 */
        int n = 0;
        for (uint32_t x = 0; x < w; x++) {
            float v = out[((size_t)4 * w + x) * 4];
            n += v > 0.02f && v < 0.98f;
        }
        assert_true(n > width_prev);
        width_prev = n;
    }
    free(src);
    free(out);
    free(depth);
}

static void poisson_sampler_statistics(void **state)
{
    (void)state;
    const double lambdas[] = {0.5, 3, 20, 63, 65, 400, 5000};
    for (size_t i = 0; i < 7; i++) {
        double l = lambdas[i], s = 0, s2 = 0;
        const int n = 200000;
        for (int k = 0; k < n; k++) {
            double u1 = (k + 0.5) / n;                       /* stratified */
            double u2 = fmod(0.5 + k * 0.6180339887498949, 1.0);
            double v = sp__poisson(l, u1, u2);
            assert_true(v >= 0 && v == floor(v));
            s += v;
            s2 += v * v;
        }
        double mean = s / n, var = s2 / n - mean * mean;
        assert_true(fabs(mean - l) < 0.01 * l + 1e-3);
        assert_true(fabs(var - l) < 0.02 * l);
    }
}

/* Mean and variance per intensity follow the model within 2 %. */
static void noise_follows_the_model(void **state)
{
    (void)state;
    const size_t n = 1u << 18;   /* pixels per intensity */
    float *img = malloc(n * 4 * sizeof *img);
    const double xs[] = {0.0, 0.01, 0.05, 0.2, 0.5, 1.0};
    sp__noise_params p = {400.0, 20000.0, 4.0, 12345u};
    double e = p.full_well * 100.0 / p.iso;
    for (size_t i = 0; i < 6; i++) {
        for (size_t q = 0; q < n * 4; q++)
            img[q] = (float)xs[i];
        sp__post_noise(img, n, 4, &p);
        for (int c = 0; c < 3; c++) {
            double s = 0, s2 = 0;
            for (size_t q = 0; q < n; q++) {
                double v = img[4 * q + c];
                s += v;
                s2 += v * v;
            }
            double mean = s / n, var = s2 / n - mean * mean;
            double model_var = xs[i] / e + (p.read_noise / e) * (p.read_noise / e);
            double sd = sqrt(model_var / n);   /* the sampling error of the mean */
            assert_true(fabs(mean - xs[i]) < 5 * sd + 1e-7);
            assert_true(fabs(var - model_var) < 0.02 * model_var);
        }
        for (size_t q = 0; q < n; q++)
            assert_true(img[4 * q + 3] == (float)xs[i]);   /* alpha untouched */
    }
    free(img);
}

/* The same seed gives the same noise whatever part of the image is
 * processed (pure function of seed and pixel); another seed differs. */
static void noise_is_counter_based(void **state)
{
    (void)state;
    const size_t n = 1000;
    float *a = malloc(n * 4 * sizeof *a), *b = malloc(n * 4 * sizeof *b);
    for (size_t q = 0; q < n * 4; q++)
        a[q] = b[q] = 0.3f;
    sp__noise_params p = {800.0, 10000.0, 2.0, 7u};
    sp__post_noise(a, n, 4, &p);
    sp__post_noise(b, n, 4, &p);
    assert_memory_equal(a, b, n * 4 * sizeof *a);
    float c[4] = {0.3f, 0.3f, 0.3f, 0.3f};
    sp__post_noise(c, 1, 4, &p);   /* pixel 0 alone */
    assert_memory_equal(a, c, sizeof c);
    for (size_t q = 0; q < n * 4; q++)
        b[q] = 0.3f;
    p.seed = 8u;
    sp__post_noise(b, n, 4, &p);
    size_t differ = 0;
    for (size_t q = 0; q < n * 4; q++)
        differ += a[q] != b[q];
    assert_true(differ > n * 2);
    free(a);
    free(b);
}

static void lens_models_invert(void **state)
{
    (void)state;
    sp__lens lenses[3] = {0};
    lenses[0].model = SP__LENS_BROWN;       /* mild barrel + tangential */
    lenses[0].k[0] = -0.28;
    lenses[0].k[1] = 0.07;
    lenses[0].k[2] = -0.002;
    lenses[0].p[0] = 0.001;
    lenses[0].p[1] = -0.0005;
    lenses[1].model = SP__LENS_BROWN;       /* rational, pincushion */
    lenses[1].k[0] = 0.12;
    lenses[1].k[1] = -0.03;
    lenses[1].k[3] = 0.05;
    lenses[2].model = SP__LENS_FISHEYE;
    lenses[2].k[0] = -0.013;
    lenses[2].k[1] = -0.0045;
    lenses[2].k[2] = 0.0011;
    lenses[2].k[3] = -0.0002;
    for (int l = 0; l < 3; l++)
        for (int j = -20; j <= 20; j++)
            for (int i = -20; i <= 20; i++) {
                double x = i * 0.03, y = j * 0.025, xd, yd, u, v;
                sp__lens_distort(&lenses[l], x, y, &xd, &yd);
                assert_int_equal(sp__lens_undistort(&lenses[l], xd, yd, &u, &v), 0);
                assert_true(fabs(u - x) < 1e-9 && fabs(v - y) < 1e-9);
            }
    /* beyond the fold of a strong barrel distortion there is no inverse */
    sp__lens strong = {0};
    strong.model = SP__LENS_BROWN;
    strong.k[0] = -0.5;
    double x, y;
    /* xd(r) = r - 0.5 r^3 peaks at r = sqrt(2/3): xd = 0.544 */
    assert_int_equal(sp__lens_undistort(&strong, 0.6, 0.0, &x, &y), -1);
    assert_true(isnan(x) && isnan(y));
    assert_int_equal(sp__lens_undistort(&strong, 0.5, 0.0, &x, &y), 0);
    assert_true(x < sqrt(2.0 / 3.0));
}

/* The fold of a radial Brown-Conrady lens, computed without the lens code:
 * r_d(r) = r (1 + k1 r^2 + k2 r^4 + k3 r^6) turns back where
 * d r_d / d r = 1 + 3 k1 s + 5 k2 s^2 + 7 k3 s^3 (s = r^2) first changes
 * sign; found by a scan in s and bisection.  0 when it never folds (s < 16). */
static double fold_radius(const double k[3])
{
    const double *c = k;
    double prev = 0, step = 1e-3;
#define DRD(s) (1 + 3 * c[0] * (s) + 5 * c[1] * (s) * (s) + 7 * c[2] * (s) * (s) * (s))
    for (double s = step; s < 16; s += step) {
        if (DRD(s) <= 0) {
            double lo = prev, hi = s;
            for (int i = 0; i < 200; i++) {
                double mid = 0.5 * (lo + hi);
                if (DRD(mid) > 0)
                    lo = mid;
                else
                    hi = mid;
            }
            return sqrt(lo);
        }
        prev = s;
    }
#undef DRD
    return 0;
}

static double radial(const double k[3], double r)
{
    double s = r * r;
    return r * (1 + k[0] * s + k[1] * s * s + k[2] * s * s * s);
}

/* The warp's map of a picture whose corners are past the fold's image
 * (distorted radius rdmax, undistorted radius rf): NaN exactly past that
 * image, and elsewhere only points before the fold. */
static void check_map_past_fold(const sp__lens *lens, double rdmax, double rf)
{
    const uint32_t w = 96, h = 64;
    double f = 0.95 * hypot(w / 2.0, h / 2.0) / (rdmax * 1.25);   /* corners at 1.25 rdmax */
    sp__pinhole k = {f, f, w / 2.0, h / 2.0, 0};
    float *map = malloc((size_t)w * h * 2 * sizeof *map);
    assert_non_null(map);
    sp__lens_map(lens, &k, 1.0, w, h, map);
    int nan_px = 0;
    for (uint32_t j = 0; j < h; j++)
        for (uint32_t i = 0; i < w; i++) {
            double xd = (i + 0.5 - k.cx) / f, yd = (j + 0.5 - k.cy) / f, rd = hypot(xd, yd);
            const float *m = map + 2 * ((size_t)j * w + i);
            if (rd > rdmax * 1.0001) {
                assert_true(isnan(m[0]) && isnan(m[1]));
                nan_px++;
            } else if (rd < rdmax * 0.9999) {
                assert_true(isfinite(m[0]) && isfinite(m[1]));
                assert_true(hypot((m[0] - k.cx) / f, (m[1] - k.cy) / f) < rf * (1 + 1e-6));
            }
        }
    assert_true(nan_px > 0);
    free(map);
}

/* The fold guard of the lens model: with strongly folding lenses (a large
 * negative k1; k1 and k2 of opposite signs, both ways round, the barrel's
 * curve rising again past its fold; a k3 that folds a pincushion), along
 * eight directions, points up to just before the fold
 * invert exactly (distort, then undistort, gives them back), points past it
 * do not (the round trip that the sampler's checks and the composite rely
 * on rejects them: the inverse fails or returns the point before the fold
 * with the same image), distorted radii past the fold's image have no
 * inverse (NaN), those below it have one before the fold; and the warp's
 * map of a picture whose corners the lens does not reach is NaN exactly
 * there and elsewhere reads only points before the fold. */
static void lens_fold_guard(void **state)
{
    (void)state;
    static const double ks[4][3] = {
        {-0.5, 0, 0},        /* r_f = sqrt(2/3) */
        {0.3, -0.3, 0},      /* pincushion that folds */
        {-0.45, 0.06, 0},    /* barrel that folds, and k2 turns it up again */
        {0.1, 0.05, -0.08},  /* k3 folds it */
    };
    for (int l = 0; l < 4; l++) {
        sp__lens lens = {0};
        lens.model = SP__LENS_BROWN;
        lens.k[0] = ks[l][0];
        lens.k[1] = ks[l][1];
        lens.k[2] = ks[l][2];
        double rf = fold_radius(ks[l]), rdmax = radial(ks[l], rf);
        assert_true(rf > 0.3 && rf < 3);
        int kept = 0, rejected = 0, none = 0, before = 0;
        for (int d = 0; d < 8; d++) {
            double a = 0.3 + d * 0.785398, ca = cos(a), sa = sin(a);
            /* before the fold: exact round trips */
            for (int i = 1; i <= 60; i++) {
                double r = rf * (0.995 * i / 60), x = r * ca, y = r * sa, xd, yd, u, v;
                sp__lens_distort(&lens, x, y, &xd, &yd);
                assert_true(fabs(hypot(xd, yd) - radial(ks[l], r)) < 1e-12);
                assert_int_equal(sp__lens_undistort(&lens, xd, yd, &u, &v), 0);
                if (!(fabs(u - x) < 1e-7 && fabs(v - y) < 1e-7))
                    fail_msg("lens %d: r = %.6f (fold %.6f): undistorted to (%g %g), not "
                             "(%g %g)", l, r, rf, u, v, x, y);
                kept++;
            }
            /* past the fold, while the image is still on this side (and
             * where the curve turns up again, a far branch Newton's method
             * can land on): the round trip does not give the point back */
            for (int i = 1; i <= 120; i++) {
                double r = rf * (1.005 + 2.0 * i / 120);
                if (radial(ks[l], r) <= 0.05 * rdmax)
                    break;
                double x = r * ca, y = r * sa, xd, yd, u, v;
                sp__lens_distort(&lens, x, y, &xd, &yd);
                int ok = sp__lens_undistort(&lens, xd, yd, &u, &v) == 0;
                if (ok) {
                    assert_true(hypot(u, v) < rf);   /* the point before the fold */
                    assert_true(fabs(u - x) > 1e-3 || fabs(v - y) > 1e-3);
                } else {
                    assert_true(isnan(u) && isnan(v));
                }
                rejected++;
            }
            /* distorted radii past the fold's image: nothing maps there */
            for (int i = 1; i <= 20; i++) {
                double rd = rdmax * (1.001 + 0.5 * i / 20), u, v;
                assert_int_equal(sp__lens_undistort(&lens, rd * ca, rd * sa, &u, &v), -1);
                assert_true(isnan(u) && isnan(v));
                none++;
            }
            /* below it: the inverse is the point before the fold */
            for (int i = 1; i <= 20; i++) {
                double rd = rdmax * (0.999 * i / 20), u, v, xd, yd;
                assert_int_equal(sp__lens_undistort(&lens, rd * ca, rd * sa, &u, &v), 0);
                assert_true(hypot(u, v) < rf);
                sp__lens_distort(&lens, u, v, &xd, &yd);
                assert_true(fabs(xd - rd * ca) < 1e-10 && fabs(yd - rd * sa) < 1e-10);
                before++;
            }
        }
        assert_true(rejected >= 8 * 10);
        printf("lens %d (k %g %g %g): fold at r = %.6f (image radius %.6f): %d points before "
               "it invert, %d past it are rejected, %d distorted radii past its image have no "
               "inverse, %d below it invert before the fold\n", l, ks[l][0], ks[l][1], ks[l][2],
               rf, rdmax, kept, rejected, none, before);
        check_map_past_fold(&lens, rdmax, rf);
    }
}

/* The fisheye's theta_d(theta) = theta (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8),
 * and its fold computed without the lens code: the least theta where
 * d theta_d / d theta = 1 + 3 k1 t^2 + 5 k2 t^4 + 7 k3 t^6 + 9 k4 t^8 stops
 * being positive (a scan of 1e-4 rad, then bisection); 0 if none below pi/2. */
static double fisheye_td(const double k[4], double t)
{
    double u = t * t;
    return t * (1 + u * (k[0] + u * (k[1] + u * (k[2] + u * k[3]))));
}

static double fisheye_fold_theta(const double k[4])
{
#define DTD(t) (1 + 3 * k[0] * (t) * (t) + 5 * k[1] * pow(t, 4) + 7 * k[2] * pow(t, 6) + \
                9 * k[3] * pow(t, 8))
    double prev = 0;
    for (double t = 1e-4; t < 1.5707963; t += 1e-4) {
        if (DTD(t) <= 0) {
            double lo = prev, hi = t;
            for (int i = 0; i < 200; i++) {
                double mid = 0.5 * (lo + hi);
                if (DTD(mid) > 0)
                    lo = mid;
                else
                    hi = mid;
            }
            return lo;
        }
        prev = t;
    }
#undef DTD
    return 0;
}

/* The fisheye model's fold guard, as lens_fold_guard for Brown: folding
 * fisheye lenses (k1 -0.3; k1 0.1 / k2 -0.2; k1 -0.45 / k2 0.09, whose curve
 * turns up again before 90 degrees, a far branch Newton's method can land
 * on; a k4 that folds it), along eight directions: points before the fold
 * invert exactly, points past it never come back (the inverse fails or is
 * the point before the fold with the same image), distorted radii past the
 * fold's image have no inverse, those below it have one before the fold,
 * and the warp's map is NaN exactly past that image.  A lens that does not
 * fold inverts up to near 90 degrees. */
static void fisheye_fold_guard(void **state)
{
    (void)state;
    static const double ks[4][4] = {
        {-0.3, 0, 0, 0},
        {0.1, -0.2, 0, 0},
        {-0.45, 0.09, 0, 0},
        {0.05, 0, 0, -0.05},
    };
    for (int l = 0; l < 4; l++) {
        sp__lens lens = {0};
        lens.model = SP__LENS_FISHEYE;
        for (int i = 0; i < 4; i++)
            lens.k[i] = ks[l][i];
        double tf = fisheye_fold_theta(ks[l]), rdmax = fisheye_td(ks[l], tf);
        assert_true(tf > 0.5 && tf < 1.5);
        int kept = 0, rejected = 0, none = 0, before = 0, rising = 0;
        for (int d = 0; d < 8; d++) {
            double a = 0.3 + d * 0.785398, ca = cos(a), sa = sin(a);
            for (int i = 1; i <= 60; i++) {
                double r = tan(tf * (0.995 * i / 60)), x = r * ca, y = r * sa, xd, yd, u, v;
                sp__lens_distort(&lens, x, y, &xd, &yd);
                assert_int_equal(sp__lens_undistort(&lens, xd, yd, &u, &v), 0);
                if (!(fabs(u - x) < 1e-7 * (1 + r) && fabs(v - y) < 1e-7 * (1 + r)))
                    fail_msg("fisheye %d: r = %.6f (fold at theta %.6f): undistorted to "
                             "(%g %g), not (%g %g)", l, r, tf, u, v, x, y);
                kept++;
            }
            for (int i = 1; i <= 60; i++) {
                double t = tf * 1.005 + (1.5707 - tf * 1.005) * i / 60;
                double r = tan(t), x = r * ca, y = r * sa, xd, yd, u, v;
                if (fisheye_td(ks[l], t) <= 0.05 * rdmax)
                    break;
                double h = 1e-6;   /* past the fold where theta_d rises again */
                if (fisheye_td(ks[l], t + h) > fisheye_td(ks[l], t - h))
                    rising++;
                sp__lens_distort(&lens, x, y, &xd, &yd);
                if (sp__lens_undistort(&lens, xd, yd, &u, &v) == 0) {
                    assert_true(atan(hypot(u, v)) < tf);
                    assert_true(fabs(u - x) > 1e-3 || fabs(v - y) > 1e-3);
                } else {
                    assert_true(isnan(u) && isnan(v));
                }
                rejected++;
            }
            for (int i = 1; i <= 20; i++) {
                double rd = rdmax * (1.001 + 0.5 * i / 20), u, v;
                assert_int_equal(sp__lens_undistort(&lens, rd * ca, rd * sa, &u, &v), -1);
                assert_true(isnan(u) && isnan(v));
                none++;
            }
            for (int i = 1; i <= 20; i++) {
                double rd = rdmax * (0.999 * i / 20), u, v, xd, yd;
                assert_int_equal(sp__lens_undistort(&lens, rd * ca, rd * sa, &u, &v), 0);
                assert_true(atan(hypot(u, v)) < tf);
                sp__lens_distort(&lens, u, v, &xd, &yd);
                assert_true(fabs(xd - rd * ca) < 1e-10 && fabs(yd - rd * sa) < 1e-10);
                before++;
            }
        }
        assert_true(rejected >= 8 * 10);
        if (l == 2)
            assert_true(rising > 0);   /* the far branch is really there */
        printf("fisheye %d (k %g %g %g %g): fold at theta = %.6f (image radius %.6f): %d points "
               "before it invert, %d past it are rejected (%d where the curve rises again), %d distorted "
               "radii past its image have no inverse, %d below it invert before the fold\n", l,
               ks[l][0], ks[l][1], ks[l][2], ks[l][3], tf, rdmax, kept, rejected, rising, none,
               before);
        check_map_past_fold(&lens, rdmax, tan(tf));
    }
    /* a lens that does not fold (OpenCV-calibrated-like): up to 89.9 degrees */
    sp__lens mild = {0};
    mild.model = SP__LENS_FISHEYE;
    mild.k[0] = -0.013;
    mild.k[1] = -0.0045;
    mild.k[2] = 0.0011;
    mild.k[3] = -0.0002;
    assert_true(fisheye_fold_theta(mild.k) == 0);
    for (int i = 1; i <= 100; i++) {
        double r = tan(1.5690 * i / 100), xd, yd, u, v;
        sp__lens_distort(&mild, r * 0.6, r * 0.8, &xd, &yd);
        assert_int_equal(sp__lens_undistort(&mild, xd, yd, &u, &v), 0);
        assert_true(fabs(u - r * 0.6) < 1e-9 * (1 + r * r) && fabs(v - r * 0.8) < 1e-9 * (1 + r * r));
    }
}

/* Nearest-neighbour warps copy source values: no id appears that was not
 * in the input; outside the lens' view ids are 0. */
static void warp_never_invents_labels(void **state)
{
    (void)state;
    const uint32_t w = 80, h = 60;
    sp__pinhole k = {70.0, 72.0, 40.5, 29.5, 0.0};
    sp__lens lens = {0};
    lens.model = SP__LENS_BROWN;
    lens.k[0] = -0.35;
    lens.k[1] = 0.1;
    float *ids = malloc((size_t)w * h * sizeof *ids), *out = malloc((size_t)w * h * sizeof *out);
    float *map = malloc((size_t)w * h * 2 * sizeof *map);
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++)
            ids[(size_t)y * w + x] = (float)(1 + (x / 9) + 10 * (y / 7));
    sp__lens_map(&lens, &k, 1.0, w, h, map);
    sp__warp(ids, out, w, h, 1, 0, 0, map, SP__WARP_NEAREST, 0.0f);
    for (size_t p = 0; p < (size_t)w * h; p++) {
        float v = out[p];
        if (v == 0.0f)
            continue;
        int found = 0;
        for (size_t q = 0; q < (size_t)w * h && !found; q++)
            found = ids[q] == v;
        assert_true(found);
        assert_true(v == floorf(v));
    }
    free(ids);
    free(out);
    free(map);
}

/* Photometric effects leave every pass alone; geometric ones warp them. */
static void photometric_effects_keep_labels(void **state)
{
    (void)state;
    const uint32_t w = 32, h = 24;
    size_t n = (size_t)w * h;
    float *rgba = malloc(n * 4 * sizeof *rgba), *depth = malloc(n * sizeof *depth);
    float *inst = malloc(n * sizeof *inst), *inst0 = malloc(n * sizeof *inst0);
    for (size_t p = 0; p < n; p++) {
        for (int c = 0; c < 4; c++)
            rgba[4 * p + c] = (float)((p * 7 + c) % 11) / 11.0f;
        depth[p] = 2.0f + (float)(p % 5);
        inst[p] = inst0[p] = (float)(p % 3);
    }
    sp__post_params pp;
    sp__post_params_default(&pp);
    pp.enabled = ~0u & ~(1u << SP__POST_DISTORTION) & ~(1u << SP__POST_CHROMATIC_ABERRATION);
    pp.lca_sigma[0] = 1.0;
    sp__post_layers l = {w, h, rgba, depth, NULL, NULL, {inst, NULL, NULL},
                         {30.0, 30.0, 16.0, 12.0, 0.0}, 0};
    assert_false(sp__post_is_geometric(&pp));
    assert_int_equal(sp__post_apply(&pp, &l), SP_OK);
    assert_memory_equal(inst, inst0, n * sizeof *inst);
    assert_true(l.display);
    for (size_t p = 0; p < n; p++)
        assert_true(isfinite(rgba[4 * p]));
    /* distortion moves them */
    pp.enabled = 1u << SP__POST_DISTORTION;
    pp.lens.k[0] = -0.3;
    assert_true(sp__post_is_geometric(&pp));
    assert_int_equal(sp__post_apply(&pp, &l), SP_OK);
    assert_memory_not_equal(inst, inst0, n * sizeof *inst);
    free(rgba);
    free(depth);
    free(inst);
    free(inst0);
}

static void kind_names_round_trip(void **state)
{
    (void)state;
    for (int k = 0; k < SP__POST_KIND_COUNT; k++) {
        sp__post_kind back;
        const char *name = sp__post_kind_name((sp__post_kind)k);
        assert_non_null(name);
        assert_int_equal(sp__post_kind_parse(name, &back), 0);
        assert_int_equal(back, k);
    }
    sp__post_kind back;
    assert_int_equal(sp__post_kind_parse("sharpen", &back), -1);
    assert_null(sp__post_kind_name(SP__POST_KIND_COUNT));
}

static void bayer_keeps_flat_colour(void **state)
{
    (void)state;
    const uint32_t w = 16, h = 12;
    float img[16 * 12 * 4];
    for (size_t p = 0; p < (size_t)w * h; p++) {
        img[4 * p] = 0.2f;
        img[4 * p + 1] = 0.5f;
        img[4 * p + 2] = 0.7f;
        img[4 * p + 3] = 1.0f;
    }
    assert_int_equal(sp__post_bayer(img, w, h, 4), SP_OK);
    for (size_t p = 0; p < (size_t)w * h; p++) {
        assert_true(img[4 * p] == 0.2f && img[4 * p + 1] == 0.5f && img[4 * p + 2] == 0.7f);
        assert_true(img[4 * p + 3] == 1.0f);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(gaussian_kernel_sums_to_one),
        cmocka_unit_test(motion_kernel_sums_to_one),
        cmocka_unit_test(blurs_preserve_energy),
        cmocka_unit_test(defocus_grows_with_distance_from_focus),
        cmocka_unit_test(poisson_sampler_statistics),
        cmocka_unit_test(noise_follows_the_model),
        cmocka_unit_test(noise_is_counter_based),
        cmocka_unit_test(lens_models_invert),
        cmocka_unit_test(lens_fold_guard),
        cmocka_unit_test(fisheye_fold_guard),
        cmocka_unit_test(warp_never_invents_labels),
        cmocka_unit_test(photometric_effects_keep_labels),
        cmocka_unit_test(kind_names_round_trip),
        cmocka_unit_test(bayer_keeps_flat_colour),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
