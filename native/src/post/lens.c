/*
 * lens.c - lens distortion models and the warp (lens.h, docs/post.md).
 */
#include "post/lens.h"

#include <math.h>
#include <string.h>

static void brown(const sp__lens *l, double x, double y, double *xd, double *yd, double jac[4])
{
    const double *k = l->k, p1 = l->p[0], p2 = l->p[1];
    double r2 = x * x + y * y;
    double n = 1 + r2 * (k[0] + r2 * (k[1] + r2 * k[2]));
    double d = 1 + r2 * (k[3] + r2 * (k[4] + r2 * k[5]));
    double rad = n / d;
    *xd = x * rad + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    *yd = y * rad + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    if (jac) {
        double dn = k[0] + r2 * (2 * k[1] + 3 * r2 * k[2]);
        double dd = k[3] + r2 * (2 * k[4] + 3 * r2 * k[5]);
        double drad = (dn * d - n * dd) / (d * d);   /* d rad / d r2 */
        jac[0] = rad + 2 * x * x * drad + 2 * p1 * y + 6 * p2 * x;
        jac[1] = 2 * x * y * drad + 2 * p1 * x + 2 * p2 * y;
        jac[2] = 2 * x * y * drad + 2 * p1 * x + 2 * p2 * y;
        jac[3] = rad + 2 * y * y * drad + 6 * p1 * y + 2 * p2 * x;
    }
}

/* theta_d(theta) of the fisheye model and its derivative. */
static double fisheye_theta(const double *k, double t, double *dt)
{
    double t2 = t * t;
    double poly = 1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])));
    if (dt)
        *dt = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])));
    return t * poly;
}

/*
 * The fisheye's fold: the least theta in (0, tmax] where d theta_d / d theta
 * = p(u) = 1 + 3 k1 u + 5 k2 u^2 + 7 k3 u^3 + 9 k4 u^4 (u = theta^2) stops
 * being positive, or tmax when it never does.  Exact up to rounding: p's
 * second derivative is a quadratic, whose roots split [0, U] into pieces
 * where p' is monotonic; p' has at most one root in each (bisection), and
 * those roots split it into pieces where p is monotonic, the first of which
 * to end at p <= 0 holds the fold (bisection again).
 */
static double fe_p(const double *k, double u)
{
    return 1 + u * (3 * k[0] + u * (5 * k[1] + u * (7 * k[2] + u * 9 * k[3])));
}

static double fe_dp(const double *k, double u)
{
    return 3 * k[0] + u * (10 * k[1] + u * (21 * k[2] + u * 36 * k[3]));
}

/* a root of g in [a, b] where g(a), g(b) differ in sign (bisection to the
 * last bit) */
static double bisect(double (*g)(const double *, double), const double *k, double a, double b)
{
    int neg_a = g(k, a) < 0;
    for (int i = 0; i < 200; i++) {
        double m = 0.5 * (a + b);
        if (!(m > a && m < b))
            break;
        if ((g(k, m) < 0) == neg_a)
            a = m;
        else
            b = m;
    }
    return a;
}

static double fisheye_fold(const double *k, double tmax)
{
    double U = tmax * tmax;
    /* p'' = 10 k2 + 42 k3 u + 108 k4 u^2: its roots in (0, U), sorted */
    double cut[8];
    int n = 0;
    cut[n++] = 0;
    double A = 108 * k[3], B = 42 * k[2], C = 10 * k[1];
    if (A == 0) {
        if (B != 0 && -C / B > 0 && -C / B < U)
            cut[n++] = -C / B;
    } else {
        double disc = B * B - 4 * A * C;
        if (disc > 0) {
            double q = -0.5 * (B + (B >= 0 ? sqrt(disc) : -sqrt(disc)));
            double r1 = q / A, r2 = q != 0 ? C / q : r1;
            if (r1 > r2) {
                double tmp = r1;
                r1 = r2;
                r2 = tmp;
            }
            if (r1 > 0 && r1 < U)
                cut[n++] = r1;
            if (r2 > 0 && r2 < U && r2 != r1)
                cut[n++] = r2;
        }
    }
    cut[n++] = U;
    /* p' monotonic on each piece: its roots split them further */
    double piece[8];
    int m = 0;
    for (int i = 0; i + 1 < n; i++) {
        piece[m++] = cut[i];
        double ga = fe_dp(k, cut[i]), gb = fe_dp(k, cut[i + 1]);
        if ((ga < 0) != (gb < 0))
            piece[m++] = bisect(fe_dp, k, cut[i], cut[i + 1]);
    }
    piece[m++] = U;
    /* p monotonic on each piece, p(0) = 1: the first to end at p <= 0 */
    for (int i = 0; i + 1 < m; i++)
        if (!(fe_p(k, piece[i + 1]) > 0))
            return sqrt(bisect(fe_p, k, piece[i], piece[i + 1]));
    return tmax;
}

void sp__lens_brown5(const double c[5], sp__lens *lens)
{
    memset(lens, 0, sizeof *lens);
    lens->model = SP__LENS_BROWN;
    lens->k[0] = c[0];
    lens->k[1] = c[1];
    lens->p[0] = c[2];
    lens->p[1] = c[3];
    lens->k[2] = c[4];
}

void sp__lens_distort(const sp__lens *lens, double x, double y, double *xd, double *yd)
{
    switch (lens->model) {
    case SP__LENS_BROWN:
        brown(lens, x, y, xd, yd, NULL);
        return;
    case SP__LENS_FISHEYE: {
        double r = sqrt(x * x + y * y);
        if (r == 0) {
            *xd = x;
            *yd = y;
            return;
        }
        double td = fisheye_theta(lens->k, atan(r), NULL);
        *xd = x * td / r;
        *yd = y * td / r;
        return;
    }
    case SP__LENS_NONE:
    default:
        *xd = x;
        *yd = y;
        return;
    }
}

/*
 * Does the radial part of a Brown lens fold at or before s = r^2 (on the
 * same ray)?  r_d = r rad(s) turns back where d r_d / d r = rad + 2 s rad'
 * is not positive (or rad's denominator is not).  Without k4..k6 that is
 * the cubic 1 + 3 k1 s + 5 k2 s^2 + 7 k3 s^3, whose least value on [0, s]
 * is at an end or a critical point (exact); with them, 256 steps of s.
 * Newton's method can converge onto a far branch where the curve has
 * turned up again (a barrel with a positive k2): such a solution is not
 * what the lens records.
 */
static int radial_fold_within(const sp__lens *l, double s_end)
{
    const double *k = l->k;
    if (!(s_end > 0))
        return 0;
    if (k[3] == 0 && k[4] == 0 && k[5] == 0) {
        double c1 = 3 * k[0], c2 = 5 * k[1], c3 = 7 * k[2];
#define G(s) (1 + (s) * (c1 + (s) * (c2 + (s) * c3)))
        if (!(G(s_end) > 0))
            return 1;
        /* critical points: c1 + 2 c2 s + 3 c3 s^2 = 0 */
        double a = 3 * c3, b = 2 * c2, c = c1, crit[2];
        int nc = 0;
        if (a == 0) {
            if (b != 0)
                crit[nc++] = -c / b;
        } else {
            double disc = b * b - 4 * a * c;
            if (disc >= 0) {
                double q = -0.5 * (b + (b >= 0 ? sqrt(disc) : -sqrt(disc)));
                crit[nc++] = q / a;
                if (q != 0)
                    crit[nc++] = c / q;
            }
        }
        for (int i = 0; i < nc; i++)
            if (crit[i] > 0 && crit[i] < s_end && !(G(crit[i]) > 0))
                return 1;
#undef G
        return 0;
    }
    for (int i = 1; i <= 256; i++) {
        double t = s_end * i / 256;
        double n = 1 + t * (k[0] + t * (k[1] + t * k[2]));
        double d = 1 + t * (k[3] + t * (k[4] + t * k[5]));
        double dn = k[0] + t * (2 * k[1] + 3 * t * k[2]);
        double dd = k[3] + t * (2 * k[4] + 3 * t * k[5]);
        if (!(d > 0) || !(n * d + 2 * t * (dn * d - n * dd) > 0))
            return 1;
    }
    return 0;
}

static int fail(double *x, double *y)
{
    *x = NAN;
    *y = NAN;
    return -1;
}

#define FISHEYE_TMAX (1.5707963267948966 - 1e-9) /* just under pi/2 */

/* The fold of a lens as undistort() takes it: the fisheye's (fisheye_fold),
 * 0 for the other models (the Brown fold is checked per point). */
static double lens_fold(const sp__lens *lens)
{
    return lens->model == SP__LENS_FISHEYE ? fisheye_fold(lens->k, FISHEYE_TMAX) : 0;
}

/* sp__lens_undistort with the lens' fold already found (lens_fold: it
 * depends on the coefficients only, so a map finds it once). */
static int undistort(const sp__lens *lens, double fold, double xd, double yd, double *x,
                     double *y)
{
    if (!isfinite(xd) || !isfinite(yd))
        return fail(x, y);
    if (lens->model == SP__LENS_FISHEYE) {
        /* radial: theta_d(t) = rd for t in [0, pi/2), on the branch before
         * the fold, where theta_d rises monotonically: Newton's method kept
         * inside a bracket (bisection when a step would leave it) */
        double rd = sqrt(xd * xd + yd * yd);
        if (rd == 0) {
            *x = xd;
            *y = yd;
            return 0;
        }
        const double tmax = FISHEYE_TMAX;
        double hi = fold, lo = 0;
        if (!(fisheye_theta(lens->k, hi, NULL) > rd))
            return fail(x, y);                  /* past the fold's image, or the horizon */
        double t = rd < hi ? rd : 0.5 * hi, dt;
        for (int it = 0; it < 200; it++) {
            double f = fisheye_theta(lens->k, t, &dt) - rd;
            if (f < 0)
                lo = t;
            else
                hi = t;
            double next = dt > 0 ? t - f / dt : lo - 1;
            if (!(next > lo && next < hi))
                next = 0.5 * (lo + hi);
            if (fabs(next - t) < 1e-16 * (1 + t) || !(hi > lo)) {
                t = next;
                break;
            }
            t = next;
        }
        double f = fisheye_theta(lens->k, t, &dt) - rd;
        if (!(dt > 0) || fabs(f) > 1e-12 * (1 + rd) || t >= tmax)
            return fail(x, y);
        double r = tan(t);
        *x = xd * r / rd;
        *y = yd * r / rd;
        return 0;
    }
    if (lens->model != SP__LENS_BROWN) {
        *x = xd;
        *y = yd;
        return 0;
    }
    double ux = xd, uy = yd, jac[4], fx, fy;
    for (int it = 0; it < 50; it++) {
        brown(lens, ux, uy, &fx, &fy, jac);
        double ex = fx - xd, ey = fy - yd;
        double det = jac[0] * jac[3] - jac[1] * jac[2];
        if (!(det > 0) || !isfinite(det))
            return fail(x, y);
        double sx = (jac[3] * ex - jac[1] * ey) / det;
        double sy = (jac[0] * ey - jac[2] * ex) / det;
        /* damped: never move by more than the point's own scale at once */
        double len = sqrt(sx * sx + sy * sy), cap = 0.5 * (1 + sqrt(ux * ux + uy * uy));
        if (len > cap) {
            sx *= cap / len;
            sy *= cap / len;
        }
        ux -= sx;
        uy -= sy;
        if (len < 1e-15)
            break;
    }
    brown(lens, ux, uy, &fx, &fy, jac);
    double det = jac[0] * jac[3] - jac[1] * jac[2];
    if (!(det > 0) || fabs(fx - xd) > 1e-12 * (1 + fabs(xd)) ||
        fabs(fy - yd) > 1e-12 * (1 + fabs(yd)) || radial_fold_within(lens, ux * ux + uy * uy))
        return fail(x, y);
    *x = ux;
    *y = uy;
    return 0;
}

int sp__lens_undistort(const sp__lens *lens, double xd, double yd, double *x, double *y)
{
    return undistort(lens, lens_fold(lens), xd, yd, x, y);
}

void sp__lens_distort_pixel(const sp__lens *lens, const sp__pinhole *k, double u, double v,
                            double *ud, double *vd)
{
    double y = (v - k->cy) / k->fy;
    double x = (u - k->cx - k->skew * y) / k->fx;
    double xd, yd;
    sp__lens_distort(lens, x, y, &xd, &yd);
    *ud = k->fx * xd + k->skew * yd + k->cx;
    *vd = k->fy * yd + k->cy;
}

static int undistort_pixel(const sp__lens *lens, double fold, const sp__pinhole *k, double ud,
                           double vd, double *u, double *v)
{
    double yd = (vd - k->cy) / k->fy;
    double xd = (ud - k->cx - k->skew * yd) / k->fx;
    double x, y;
    if (undistort(lens, fold, xd, yd, &x, &y) != 0)
        return fail(u, v);
    *u = k->fx * x + k->skew * y + k->cx;
    *v = k->fy * y + k->cy;
    return 0;
}

int sp__lens_undistort_pixel(const sp__lens *lens, const sp__pinhole *k, double ud, double vd,
                             double *u, double *v)
{
    return undistort_pixel(lens, lens_fold(lens), k, ud, vd, u, v);
}

void sp__lens_map(const sp__lens *lens, const sp__pinhole *k, double scale,
                  uint32_t width, uint32_t height, float *map)
{
    double fold = lens_fold(lens);
    for (uint32_t j = 0; j < height; j++)
        for (uint32_t i = 0; i < width; i++) {
            double ud = i + 0.5, vd = j + 0.5, u, v;
            if (scale != 1.0) {
                ud = k->cx + (ud - k->cx) / scale;
                vd = k->cy + (vd - k->cy) / scale;
            }
            undistort_pixel(lens, fold, k, ud, vd, &u, &v);
            float *m = map + 2 * ((size_t)j * width + i);
            m[0] = (float)u;
            m[1] = (float)v;
        }
}

int sp__warp_nearest_pixel(float u, float v, uint32_t src_width, uint32_t src_height,
                           int32_t src_x0, int32_t src_y0, size_t *index)
{
    if (!(u >= (float)src_x0 && v >= (float)src_y0 &&
          u <= (float)((int64_t)src_x0 + src_width) &&
          v <= (float)((int64_t)src_y0 + src_height)))   /* also NaN */
        return 0;
    int64_t i = (int64_t)floorf(u) - src_x0, j = (int64_t)floorf(v) - src_y0;
    if (i < 0)
        i = 0;
    if (j < 0)
        j = 0;
    if (i >= (int64_t)src_width)
        i = (int64_t)src_width - 1;
    if (j >= (int64_t)src_height)
        j = (int64_t)src_height - 1;
    *index = (size_t)j * src_width + (size_t)i;
    return 1;
}

void sp__warp_region(const float *src, uint32_t src_width, uint32_t src_height, int32_t src_x0,
                     int32_t src_y0, float *out, uint32_t width, uint32_t height,
                     uint32_t channels, uint32_t first, uint32_t count, const float *map,
                     sp__warp_filter filter, float outside)
{
    uint32_t c0 = count ? first : 0, c1 = count ? first + count : channels;
    if (c1 > channels)
        c1 = channels;
    size_t n = (size_t)width * height;
    long wm = (long)src_width - 1, hm = (long)src_height - 1;
    for (size_t p = 0; p < n; p++) {
        float u = map[2 * p], v = map[2 * p + 1];
        float *o = out + p * channels;
        if (filter == SP__WARP_NEAREST) {
            size_t q;
            if (!sp__warp_nearest_pixel(u, v, src_width, src_height, src_x0, src_y0, &q)) {
                for (uint32_t c = c0; c < c1; c++)
                    o[c] = outside;
                continue;
            }
            const float *s = src + q * channels;
            for (uint32_t c = c0; c < c1; c++)
                o[c] = s[c];
            continue;
        }
        if (!(u >= (float)src_x0 && v >= (float)src_y0 &&
              u <= (float)((int64_t)src_x0 + src_width) &&
              v <= (float)((int64_t)src_y0 + src_height))) {   /* also NaN */
            for (uint32_t c = c0; c < c1; c++)
                o[c] = outside;
            continue;
        }
        /* weights in the output's coordinates, taps offset into the source */
        float sx = u - 0.5f, sy = v - 0.5f;
        float fx0 = floorf(sx), fy0 = floorf(sy);
        float tx = sx - fx0, ty = sy - fy0;
        long x0 = (long)fx0 - src_x0, y0 = (long)fy0 - src_y0, x1 = x0 + 1, y1 = y0 + 1;
        x0 = x0 < 0 ? 0 : x0 > wm ? wm : x0;
        x1 = x1 < 0 ? 0 : x1 > wm ? wm : x1;
        y0 = y0 < 0 ? 0 : y0 > hm ? hm : y0;
        y1 = y1 < 0 ? 0 : y1 > hm ? hm : y1;
        const float *s00 = src + ((size_t)y0 * src_width + (size_t)x0) * channels;
        const float *s10 = src + ((size_t)y0 * src_width + (size_t)x1) * channels;
        const float *s01 = src + ((size_t)y1 * src_width + (size_t)x0) * channels;
        const float *s11 = src + ((size_t)y1 * src_width + (size_t)x1) * channels;
        for (uint32_t c = c0; c < c1; c++) {
            float a = s00[c] + tx * (s10[c] - s00[c]);
            float b = s01[c] + tx * (s11[c] - s01[c]);
            o[c] = a + ty * (b - a);
        }
    }
}

void sp__warp(const float *src, float *out, uint32_t width, uint32_t height,
              uint32_t channels, uint32_t first, uint32_t count, const float *map,
              sp__warp_filter filter, float outside)
{
    sp__warp_region(src, width, height, 0, 0, out, width, height, channels, first, count, map,
                    filter, outside);
}

/* Widen the bounds lo[2], hi[2] by the source of output position (ud, vd). */
static void overscan_sample(const sp__lens *lens, const sp__pinhole *k, double scale, double ud,
                            double vd, double lo[2], double hi[2])
{
    if (scale != 1.0) {
        ud = k->cx + (ud - k->cx) / scale;
        vd = k->cy + (vd - k->cy) / scale;
    }
    double u, v;
    if (sp__lens_undistort_pixel(lens, k, ud, vd, &u, &v) != 0)
        return;
    /* as the map stores it */
    u = (float)u;
    v = (float)v;
    lo[0] = u < lo[0] ? u : lo[0];
    lo[1] = v < lo[1] ? v : lo[1];
    hi[0] = u > hi[0] ? u : hi[0];
    hi[1] = v > hi[1] ? v : hi[1];
}

void sp__lens_overscan(const sp__lens *lens, const sp__pinhole *k, const double *scales,
                       size_t nscales, uint32_t width, uint32_t height, uint32_t max_x,
                       uint32_t max_y, uint32_t margin[4])
{
    margin[0] = margin[1] = margin[2] = margin[3] = 0;
    if (!width || !height)
        return;
    double lo[2] = {0, 0}, hi[2] = {width, height};
    static const double one = 1.0;
    /* the inner grid: every 8th pixel, sparser beyond 256 x 256 points */
    uint32_t step = 8;
    while ((uint64_t)(width / step) * (height / step) > 65536)
        step *= 2;
    if (!scales || !nscales) {
        scales = &one;
        nscales = 1;
    }
    for (size_t s = 0; s < nscales; s++) {
        double sc = scales[s];
        for (uint32_t i = 0; i < width; i++) {
            overscan_sample(lens, k, sc, i + 0.5, 0.5, lo, hi);
            overscan_sample(lens, k, sc, i + 0.5, height - 0.5, lo, hi);
        }
        for (uint32_t j = 0; j < height; j++) {
            overscan_sample(lens, k, sc, 0.5, j + 0.5, lo, hi);
            overscan_sample(lens, k, sc, width - 0.5, j + 0.5, lo, hi);
        }
        for (uint32_t j = step / 2; j < height; j += step)
            for (uint32_t i = step / 2; i < width; i += step)
                overscan_sample(lens, k, sc, i + 0.5, j + 0.5, lo, hi);
    }
    const double pad = 2;
    double need[4] = {-lo[0], -lo[1], hi[0] - width, hi[1] - height};
    const uint32_t cap[4] = {max_x, max_y, max_x, max_y};
    for (int e = 0; e < 4; e++) {
        if (!(need[e] > 0))
            continue;
        double m = ceil(need[e]) + pad;
        margin[e] = m > cap[e] ? cap[e] : (uint32_t)m;
    }
}

