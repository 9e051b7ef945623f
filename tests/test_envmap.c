/* test_envmap.c - native/src/render/envmap.h (Cycles' equirectangular convention,
 * world rotation, importance sampling) and native/src/render/distribution2d.h. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/distribution2d.h"
#include "render/envmap.h"
#include "io/image_io.h"
#include "render/texture.h"

#define PI 3.14159265358979323846

static void assert_close(double a, double b, double tol)
{
    if (!(fabs(a - b) <= tol))
        fail_msg("%.9g != %.9g (tolerance %g)", a, b, tol);
}

static void assert_rel(double a, double b, double rel, const char *what)
{
    if (!(fabs(a - b) <= rel * fabs(b)))
        fail_msg("%s: %.9g != %.9g (relative tolerance %g, off by %.3g%%)", what, a, b, rel,
                 100.0 * fabs(a - b) / fabs(b));
}

/* ---- a fixed-seed RNG (splitmix64) ---------------------------------------- */

typedef struct rng {
    uint64_t s;
} rng;

static uint64_t rng_next(rng *r)
{
    uint64_t z = (r->s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

static float rng_float(rng *r)
{
    return (float)(rng_next(r) >> 40) * 0x1p-24f;
}

/* ---- helpers ----------------------------------------------------------------- */

/* The direction of Blender (u, v), computed independently (double). */
static sp__v3 dir_of_uv(double u, double v)
{
    double phi = PI - 2.0 * PI * u, theta = PI * (1.0 - v);
    return sp__v3_make((float)(sin(theta) * cos(phi)), (float)(sin(theta) * sin(phi)),
                       (float)cos(theta));
}

/* Rz(deg) d, double precision. */
static sp__v3 rot_z(sp__v3 d, double deg)
{
    double a = deg * PI / 180.0, c = cos(a), s = sin(a);
    return sp__v3_make((float)(c * d.x - s * d.y), (float)(s * d.x + c * d.y), d.z);
}

typedef void (*texel_fn)(int x, int y, int w, int h, float rgb[3]);

static sp__texture make_map(int w, int h, texel_fn fn)
{
    sp__image img = {0};
    img.width = w;
    img.height = h;
    img.channels = 3;
    img.pixels = calloc((size_t)w * (size_t)h * 3, sizeof(float));
    assert_non_null(img.pixels);
    if (fn)
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++)
                fn(x, y, w, h, img.pixels + ((size_t)y * (size_t)w + (size_t)x) * 3);
    sp__texture t;
    assert_int_equal(sp__texture_from_image(&img, &t), SP_OK);
    return t;
}

static sp__envmap *new_env(const sp__texture *t)
{
    sp__envmap *e = NULL;
    char *err = NULL;
    sp_status st = sp__envmap_new(t, &e, &err);
    if (st != SP_OK)
        fail_msg("sp__envmap_new: %s (%s)", sp_status_string(st), err ? err : "");
    assert_null(err);
    assert_non_null(e);
    return e;
}

/* A sky: a bright sun-like spot, a gradient and some texture. */
static void sky_texel(int x, int y, int w, int h, float rgb[3])
{
    double u = (x + 0.5) / w, v = 1.0 - (y + 0.5) / h;
    double du = u - 0.3, dv = v - 0.8;
    double spot = 200.0 * exp(-(du * du + dv * dv) / (2 * 0.02 * 0.02));
    double base = 0.2 + 0.8 * v + 0.1 * sin(17.0 * u) * cos(5.0 * v);
    rgb[0] = (float)(base + spot);
    rgb[1] = (float)(0.9 * base + 0.8 * spot);
    rgb[2] = (float)(1.2 * base + 0.5 * spot);
}

/* A mild map for Monte Carlo checks of the pdf itself. */
static void mild_texel(int x, int y, int w, int h, float rgb[3])
{
    double u = (x + 0.5) / w, v = 1.0 - (y + 0.5) / h;
    double l = 0.5 + 0.4 * sin(2 * PI * u) + 0.6 * v;
    rgb[0] = rgb[1] = rgb[2] = (float)l;
}

static float lum(sp__v3 c)
{
    return sp__luminance(c);
}

/* Midpoint-rule integral over the sphere of f(dir) on an nphi x ntheta grid
 * in (phi, theta). */
typedef double (*sphere_fn)(const sp__envmap *e, sp__v3 d, const void *ctx);

static double sphere_integral(const sp__envmap *e, int nphi, int ntheta, sphere_fn f,
                              const void *ctx)
{
    double sum = 0.0, dth = PI / ntheta, dph = 2 * PI / nphi;
    for (int j = 0; j < ntheta; j++) {
        double th = (j + 0.5) * dth, st = sin(th), ct = cos(th), row = 0.0;
        for (int i = 0; i < nphi; i++) {
            double ph = (i + 0.5) * dph;
            sp__v3 d = sp__v3_make((float)(st * cos(ph)), (float)(st * sin(ph)), (float)ct);
            row += f(e, d, ctx);
        }
        sum += row * st * dth * dph;
    }
    return sum;
}

static double pdf_fn(const sp__envmap *e, sp__v3 d, const void *ctx)
{
    return sp__envmap_pdf(e, d, *(const float *)ctx);
}

typedef struct irr_ctx {
    sp__v3 n;
    float rot;
} irr_ctx;

static double irradiance_fn(const sp__envmap *e, sp__v3 d, const void *ctx)
{
    const irr_ctx *c = ctx;
    double cosv = sp__v3_dot(c->n, d);
    return cosv > 0 ? cosv * lum(sp__envmap_eval(e, d, c->rot, 1.0f)) : 0.0;
}

static double radiance_fn(const sp__envmap *e, sp__v3 d, const void *ctx)
{
    return lum(sp__envmap_eval(e, d, *(const float *)ctx, 1.0f));
}

/* Importance-sampled estimate of the irradiance at normal n (luminance). */
static double irradiance_is(const sp__envmap *e, sp__v3 n, float rot, int count, uint64_t seed)
{
    rng r = {seed};
    double sum = 0.0;
    for (int i = 0; i < count; i++) {
        sp__v3 d;
        float pdf;
        sp__v3 L = sp__envmap_sample(e, rng_float(&r), rng_float(&r), rot, 1.0f, &d, &pdf);
        if (pdf > 0.0f) {
            double c = sp__v3_dot(n, d);
            if (c > 0)
                sum += lum(L) * c / pdf;
        }
    }
    return sum / count;
}

/* ---- convention ------------------------------------------------------------------ */

static void test_convention(void **state)
{
    (void)state;
    float uv[2];
    /* Cycles: u = (atan2(y, x) - pi) / (-2 pi), v = (acos(z) - pi) / (-pi) */
    sp__envmap_direction_to_uv(sp__v3_make(1, 0, 0), 0, uv);
    assert_close(uv[0], 0.5, 1e-6);
    assert_close(uv[1], 0.5, 1e-6);
    sp__envmap_direction_to_uv(sp__v3_make(0, 1, 0), 0, uv);
    assert_close(uv[0], 0.25, 1e-6);
    sp__envmap_direction_to_uv(sp__v3_make(0, -1, 0), 0, uv);
    assert_close(uv[0], 0.75, 1e-6);
    sp__envmap_direction_to_uv(sp__v3_make(-1, 1e-7f, 0), 0, uv);
    assert_close(uv[0], 0.0, 1e-6); /* -X: the left edge ... */
    sp__envmap_direction_to_uv(sp__v3_make(-1, -1e-7f, 0), 0, uv);
    assert_close(uv[0], 1.0, 1e-6); /* ... and the right edge */
    sp__envmap_direction_to_uv(sp__v3_make(0, 0, 1), 0, uv);
    assert_close(uv[1], 1.0, 1e-6); /* zenith: v = 1, the top row */
    sp__envmap_direction_to_uv(sp__v3_make(0, 0, -1), 0, uv);
    assert_close(uv[1], 0.0, 1e-6);
    sp__envmap_direction_to_uv(sp__v3_make(0.70710678f, 0, 0.70710678f), 0, uv);
    assert_close(uv[1], 0.75, 1e-6);
    /* rotation: the Mapping node's Rz(r) applied to the direction */
    sp__envmap_direction_to_uv(sp__v3_make(1, 0, 0), 90, uv);
    assert_close(uv[0], 0.25, 1e-6); /* +X looks where +Y looked */
    sp__envmap_direction_to_uv(sp__v3_make(0, 1, 0), 90, uv);
    assert_close(fmin(uv[0], 1.0 - uv[0]), 0.0, 1e-6); /* +Y looks where -X looked (u = 0 or 1) */
    sp__envmap_direction_to_uv(sp__v3_make(1, 0, 0), -90, uv);
    assert_close(uv[0], 0.75, 1e-6);
    /* inverse */
    rng r = {7};
    for (int i = 0; i < 1000; i++) {
        float in[2] = {rng_float(&r), 0.01f + 0.98f * rng_float(&r)}, back[2];
        float rot = 360.0f * rng_float(&r) - 180.0f;
        sp__v3 d = sp__envmap_uv_to_direction(in, rot);
        assert_close(sp__v3_length(d), 1.0, 1e-6);
        sp__v3 e = rot_z(dir_of_uv(in[0], in[1]), -rot);
        assert_close(d.x, e.x, 2e-6);
        assert_close(d.y, e.y, 2e-6);
        assert_close(d.z, e.z, 2e-6);
        sp__envmap_direction_to_uv(d, rot, back);
        double du = fabs(back[0] - in[0]);
        assert_true(du < 1e-5 || fabs(du - 1.0) < 1e-5);
        assert_close(back[1], in[1], 1e-5);
    }
}

static void columns_1_2(int x, int y, int w, int h, float rgb[3])
{
    (void)y, (void)w, (void)h;
    rgb[0] = rgb[1] = rgb[2] = (x == 1 || x == 2) ? 5.0f : 0.0f;
}

static void one_texel(int x, int y, int w, int h, float rgb[3])
{
    (void)w, (void)h;
    if (x == 12 && y == 2) {
        rgb[0] = 3, rgb[1] = 2, rgb[2] = 1;
    }
}

static void top_row(int x, int y, int w, int h, float rgb[3])
{
    (void)x, (void)w, (void)h;
    rgb[0] = rgb[1] = rgb[2] = y == 0 ? 7.0f : 0.0f;
}

static void test_eval_known_texels(void **state)
{
    (void)state;
    /* 8 columns: u = 0.25 (+Y) is halfway between columns 1 and 2 */
    sp__texture t = make_map(8, 4, columns_1_2);
    sp__envmap *e = new_env(&t);
    assert_close(sp__envmap_eval(e, sp__v3_make(0, 1, 0), 0, 1).x, 5, 1e-5);
    assert_close(sp__envmap_eval(e, sp__v3_make(1, 0, 0), 0, 1).x, 0, 1e-5);
    assert_close(sp__envmap_eval(e, sp__v3_make(1, 0, 0), 90, 1).x, 5, 1e-4);
    assert_close(sp__envmap_eval(e, sp__v3_make(-1, 0, 0), 90, 1).x, 0, 1e-4);
    assert_close(sp__envmap_eval(e, sp__v3_make(-1, 0, 0), -90, 1).x, 5, 1e-4);
    assert_close(sp__envmap_eval(e, sp__v3_make(0, 1, 0), 0, 2.5f).y, 12.5, 1e-4);
    sp__envmap_free(e);
    sp__texture_free(&t);

    /* one texel: column 12, top-first row 2 of 16 x 8 */
    t = make_map(16, 8, one_texel);
    e = new_env(&t);
    sp__v3 d = dir_of_uv(12.5 / 16, 1.0 - 2.5 / 8);
    sp__v3 L = sp__envmap_eval(e, d, 0, 1);
    assert_close(L.x, 3, 1e-4);
    assert_close(L.y, 2, 1e-4);
    assert_close(L.z, 1, 1e-4);
    /* the world turned by r: the texel is now seen towards Rz(-r) d */
    const float rots[] = {90, 37, -123.5f, 360};
    for (size_t i = 0; i < sizeof rots / sizeof rots[0]; i++) {
        L = sp__envmap_eval(e, rot_z(d, -rots[i]), rots[i], 1);
        assert_close(L.x, 3, 1e-3);
        assert_close(L.z, 1, 1e-3);
        if (fmodf(rots[i], 360.0f) != 0.0f)
            assert_close(sp__envmap_eval(e, d, rots[i], 1).x, 0, 1e-6);
    }
    /* half a texel away: half the value (bilinear) */
    sp__v3 h = dir_of_uv(13.0 / 16, 1.0 - 2.5 / 8);
    assert_close(sp__envmap_eval(e, h, 0, 1).x, 1.5, 1e-4);
    sp__envmap_free(e);
    sp__texture_free(&t);

    /* the zenith: Repeat blends the top row with the bottom row, as Cycles */
    t = make_map(8, 8, top_row);
    e = new_env(&t);
    assert_close(sp__envmap_eval(e, sp__v3_make(0, 0, 1), 0, 1).x, 3.5, 1e-4);
    assert_close(sp__envmap_eval(e, dir_of_uv(0.3, 1.0 - 0.5 / 8), 0, 1).x, 7, 1e-4);
    assert_close(sp__envmap_eval(e, sp__v3_make(0, 0, -1), 0, 1).x, 3.5, 1e-4);
    sp__envmap_free(e);
    sp__texture_free(&t);
}

static void test_eval_rotation_identity(void **state)
{
    (void)state;
    sp__texture t = make_map(32, 16, sky_texel);
    sp__envmap *e = new_env(&t);
    rng r = {99};
    for (int i = 0; i < 2000; i++) {
        float z = 2 * rng_float(&r) - 1, ph = (float)(2 * PI) * rng_float(&r);
        float s = sqrtf(fmaxf(0, 1 - z * z));
        sp__v3 d = sp__v3_make(s * cosf(ph), s * sinf(ph), z);
        float rot = 720 * rng_float(&r) - 360;
        sp__v3 a = sp__envmap_eval(e, d, rot, 1), b = sp__envmap_eval(e, rot_z(d, rot), 0, 1);
        assert_close(a.x, b.x, 1e-3 * (1 + fabs(b.x)));
        assert_close(a.z, b.z, 1e-3 * (1 + fabs(b.z)));
    }
    sp__envmap_free(e);
    sp__texture_free(&t);
}

/* ---- the distribution --------------------------------------------------------------- */

static void test_pdf_normalised(void **state)
{
    (void)state;
    sp__texture t = make_map(64, 32, sky_texel);
    sp__envmap *e = new_env(&t);
    assert_true(sp__envmap_bytes(e) >= 64 * 33 * sizeof(float));
    float rot = 0;
    /* grid cells aligned with the texels: exact up to rounding */
    assert_close(sphere_integral(e, 512, 256, pdf_fn, &rot), 1.0, 1e-3);
    rot = 123.4f;
    assert_close(sphere_integral(e, 1000, 500, pdf_fn, &rot), 1.0, 1e-2);
    sp__envmap_free(e);
    sp__texture_free(&t);

    /* Monte Carlo with uniform directions, on a mild map */
    t = make_map(48, 24, mild_texel);
    e = new_env(&t);
    rng r = {2022};
    double sum = 0;
    const int n = 400000;
    for (int i = 0; i < n; i++) {
        float z = 2 * rng_float(&r) - 1, ph = (float)(2 * PI) * rng_float(&r);
        float s = sqrtf(fmaxf(0, 1 - z * z));
        sum += sp__envmap_pdf(e, sp__v3_make(s * cosf(ph), s * sinf(ph), z), 17.0f);
    }
    assert_close(sum / n * 4 * PI, 1.0, 1e-2);
    sp__envmap_free(e);
    sp__texture_free(&t);
}

static void test_sample_consistency(void **state)
{
    (void)state;
    sp__texture t = make_map(64, 32, sky_texel);
    sp__envmap *e = new_env(&t);
    rng r = {5};
    int zero = 0;
    for (int i = 0; i < 20000; i++) {
        float rot = (i % 3) ? 0.0f : 360 * rng_float(&r);
        float u1 = rng_float(&r), u2 = rng_float(&r), pdf = -1;
        sp__v3 d;
        sp__v3 L = sp__envmap_sample(e, u1, u2, rot, 2.0f, &d, &pdf);
        assert_close(sp__v3_length(d), 1.0, 1e-5);
        assert_true(pdf == sp__envmap_pdf(e, d, rot)); /* bit for bit */
        sp__v3 E = sp__envmap_eval(e, d, rot, 2.0f);
        assert_true(L.x == E.x && L.y == E.y && L.z == E.z);
        assert_true(isfinite(pdf) && pdf >= 0);
        zero += pdf == 0;
    }
    assert_true(zero < 5);
    /* extreme and out-of-range numbers still give a valid direction */
    const float us[] = {0.0f, 0x1.fffffep-1f, 1.0f, -1.0f, NAN};
    for (size_t i = 0; i < sizeof us / sizeof us[0]; i++) {
        sp__v3 d;
        float pdf;
        sp__envmap_sample(e, us[i], us[(i + 2) % 5], 0, 1, &d, &pdf);
        assert_close(sp__v3_length(d), 1.0, 1e-5);
        assert_true(isfinite(pdf));
    }
    sp__envmap_free(e);
    sp__texture_free(&t);
}

/* Histogram of sampled directions vs the pdf integrated over coarse bins. */
static void check_histogram(const sp__envmap *e, float rot)
{
    enum { NU = 16, NV = 8, FINE = 16, N = 200000 };
    double expect[NV][NU] = {{0}};
    int count[NV][NU] = {{0}};
    /* expected probability: integral of the pdf over the bin in (u, v) */
    for (int j = 0; j < NV * FINE; j++)
        for (int i = 0; i < NU * FINE; i++) {
            double u = (i + 0.5) / (NU * FINE), v = (j + 0.5) / (NV * FINE);
            float uv[2] = {(float)u, (float)v};
            sp__v3 d = sp__envmap_uv_to_direction(uv, rot);
            double st = sin(PI * (1 - v));
            double dA = 2 * PI * PI * st / ((double)NU * FINE * NV * FINE);
            expect[j / FINE][i / FINE] += sp__envmap_pdf(e, d, rot) * dA;
        }
    rng r = {11 + (uint64_t)rot};
    for (int k = 0; k < N; k++) {
        sp__v3 d;
        float pdf, uv[2];
        sp__envmap_sample(e, rng_float(&r), rng_float(&r), rot, 1, &d, &pdf);
        sp__envmap_direction_to_uv(d, rot, uv);
        int i = (int)(uv[0] * NU), j = (int)(uv[1] * NV);
        i = i < 0 ? 0 : (i >= NU ? NU - 1 : i);
        j = j < 0 ? 0 : (j >= NV ? NV - 1 : j);
        count[j][i]++;
    }
    double chi2 = 0, total = 0, rest_e = 0;
    int rest_c = 0, dof = 0;
    for (int j = 0; j < NV; j++)
        for (int i = 0; i < NU; i++) {
            double ex = expect[j][i] * N;
            total += expect[j][i];
            if (ex < 10) {
                rest_e += ex;
                rest_c += count[j][i];
                continue;
            }
            chi2 += (count[j][i] - ex) * (count[j][i] - ex) / ex;
            dof++;
        }
    if (rest_e > 0) {
        chi2 += (rest_c - rest_e) * (rest_c - rest_e) / (rest_e > 1 ? rest_e : 1);
        dof++;
    }
    assert_close(total, 1.0, 1e-2);
    /* chi-square with dof - 1 degrees of freedom: mean dof, sd sqrt(2 dof) */
    if (!(chi2 < dof + 6 * sqrt(2.0 * dof)))
        fail_msg("chi-square %.1f with %d bins (rotation %g)", chi2, dof, rot);
}

static void test_sample_histogram(void **state)
{
    (void)state;
    sp__texture t = make_map(64, 32, sky_texel);
    sp__envmap *e = new_env(&t);
    check_histogram(e, 0);
    check_histogram(e, 50);
    sp__envmap_free(e);
    sp__texture_free(&t);
}

static void test_importance_estimate(void **state)
{
    (void)state;
    sp__texture t = make_map(64, 32, sky_texel);
    sp__envmap *e = new_env(&t);
    const sp__v3 normals[] = {sp__v3_make(0, 0, 1), sp__v3_normalize(sp__v3_make(1, -2, 0.5f)),
                              sp__v3_make(0, 0, -1)};
    const float rots[] = {0, 30, 250};
    for (size_t i = 0; i < 3; i++) {
        irr_ctx c = {normals[i], rots[i]};
        double grid = sphere_integral(e, 2048, 1024, irradiance_fn, &c);
        double mc = irradiance_is(e, c.n, c.rot, 200000, 42 + i);
        assert_rel(mc, grid, 1e-2, "irradiance");
    }
    /* mean radiance: (1/4pi) integral of L */
    float rot = 75;
    double grid = sphere_integral(e, 2048, 1024, radiance_fn, &rot) / (4 * PI);
    rng r = {3};
    double sum = 0;
    const int n = 200000;
    for (int k = 0; k < n; k++) {
        sp__v3 d;
        float pdf;
        sp__v3 L = sp__envmap_sample(e, rng_float(&r), rng_float(&r), rot, 1, &d, &pdf);
        if (pdf > 0)
            sum += lum(L) / pdf;
    }
    assert_rel(sum / n / (4 * PI), grid, 1e-2, "mean radiance");
    sp__envmap_free(e);
    sp__texture_free(&t);
}

static void test_forest_hdri(void **state)
{
    (void)state;
    sp__texture t;
    char *err = NULL;
    sp_status st = sp__texture_load(SP_SOURCE_DIR "/materials_db/hdri/forest.exr",
                                    SP_COLORSPACE_LINEAR, &t, &err);
    if (st != SP_OK)
        fail_msg("forest.exr: %s", err ? err : sp_status_string(st));
    assert_int_equal(t.width, 1024);
    assert_int_equal(t.height, 512);
    assert_int_equal(t.srgb_encoded, 0);
    sp__envmap *e = new_env(&t);
    assert_true(sp__envmap_bytes(e) > (size_t)1024 * 512 * sizeof(float));
    float rot = 0;
    assert_close(sphere_integral(e, 1024, 512, pdf_fn, &rot), 1.0, 2e-3);
    rng r = {1};
    for (int i = 0; i < 5000; i++) {
        sp__v3 d;
        float pdf;
        sp__v3 L = sp__envmap_sample(e, rng_float(&r), rng_float(&r), 96.6f, 1, &d, &pdf);
        assert_true(isfinite(pdf) && pdf >= 0);
        assert_true(isfinite(L.x) && isfinite(L.y) && isfinite(L.z));
        assert_true(pdf == sp__envmap_pdf(e, d, 96.6f));
    }
    irr_ctx c = {sp__v3_make(0, 0, 1), 96.6f};
    double grid = sphere_integral(e, 2048, 1024, irradiance_fn, &c);
    double mc = irradiance_is(e, c.n, c.rot, 200000, 77);
    assert_true(grid > 0);
    assert_rel(mc, grid, 1e-2, "forest irradiance");
    sp__envmap_free(e);
    sp__texture_free(&t);
}

/* ---- bad inputs ----------------------------------------------------------------------- */

static void check_uniform(const sp__envmap *e, int black)
{
    rng r = {8};
    double zsum = 0;
    const int n = 100000;
    for (int i = 0; i < n; i++) {
        sp__v3 d;
        float pdf;
        sp__v3 L = sp__envmap_sample(e, rng_float(&r), rng_float(&r), 10, 1, &d, &pdf);
        assert_close(pdf, 1.0 / (4 * PI), 1e-7);
        assert_close(sp__envmap_pdf(e, d, 10), 1.0 / (4 * PI), 1e-7);
        assert_close(sp__v3_length(d), 1.0, 1e-5);
        if (black)
            assert_true(L.x == 0 && L.y == 0 && L.z == 0);
        zsum += d.z;
    }
    assert_close(zsum / n, 0.0, 1e-2);
}

static void test_degenerate_maps(void **state)
{
    (void)state;
    /* zero size: a black world, uniform sampling */
    sp__texture empty;
    memset(&empty, 0, sizeof empty);
    sp__envmap *e = new_env(&empty);
    sp__v3 L = sp__envmap_eval(e, sp__v3_make(0, 0, 1), 0, 1);
    assert_true(L.x == 0 && L.y == 0 && L.z == 0);
    check_uniform(e, 1);
    sp__envmap_free(e);

    /* all black: uniform sampling */
    sp__texture t = make_map(16, 8, NULL);
    e = new_env(&t);
    check_uniform(e, 1);
    sp__envmap_free(e);
    sp__texture_free(&t);

    /* constant */
    assert_int_equal(sp__envmap_new_constant(sp__v3_make(1, 2, 3), &e), SP_OK);
    L = sp__envmap_eval(e, sp__v3_make(0.6f, 0, 0.8f), 45, 2);
    assert_close(L.x, 2, 0);
    assert_close(L.z, 6, 0);
    check_uniform(e, 0);
    /* irradiance of a uniform sky: pi L */
    double irr = irradiance_is(e, sp__v3_make(0, 0, 1), 0, 200000, 9);
    assert_rel(irr, PI * lum(sp__v3_make(1, 2, 3)), 1e-2, "uniform irradiance");
    assert_true(sp__envmap_bytes(e) > 0);
    sp__envmap_free(e);
    sp__envmap_free(NULL);
}

static void test_bad_arguments(void **state)
{
    (void)state;
    sp__envmap *e = (sp__envmap *)&e;
    char *err = NULL;
    assert_int_equal(sp__envmap_new(NULL, &e, &err), SP_ERROR_INVALID_ARGUMENT);
    assert_null(e);
    assert_non_null(err);
    free(err);
    sp__texture t;
    memset(&t, 0, sizeof t);
    assert_int_equal(sp__envmap_new(&t, NULL, NULL), SP_ERROR_INVALID_ARGUMENT);
    t.width = -1;
    t.height = 4;
    assert_int_equal(sp__envmap_new(&t, &e, NULL), SP_ERROR_INVALID_ARGUMENT);
    float px[4] = {1, 1, 1, 1};
    t.width = 2;
    t.height = 2;
    t.channels = 1;
    assert_int_equal(sp__envmap_new(&t, &e, NULL), SP_ERROR_INVALID_ARGUMENT); /* no texels */
    t.texels = px;
    t.channels = 5;
    err = NULL;
    assert_int_equal(sp__envmap_new(&t, &e, &err), SP_ERROR_INVALID_ARGUMENT);
    assert_non_null(err);
    free(err);
    t.channels = 1;
    assert_int_equal(sp__envmap_new(&t, &e, NULL), SP_OK); /* a valid 2 x 2 gray map */
    assert_close(sp__envmap_eval(e, sp__v3_make(0, 1, 0), 0, 1).y, 1, 1e-6);
    sp__envmap_free(e);

    assert_int_equal(sp__envmap_new_constant(sp__v3_make(NAN, 0, 0), &e), SP_ERROR_INVALID_ARGUMENT);
    assert_null(e);
    assert_int_equal(sp__envmap_new_constant(sp__v3_make(0, INFINITY, 0), &e),
                     SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp__envmap_new_constant(sp__v3_make(0, 0, -1), &e),
                     SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp__envmap_new_constant(sp__v3_make(0, 0, 0), NULL),
                     SP_ERROR_INVALID_ARGUMENT);
}

static void test_non_finite_texels(void **state)
{
    (void)state;
    /* a texture built by hand (not through sp__texture_from_image) */
    enum { W = 16, H = 8 };
    float *px = calloc(W * H * 3, sizeof(float));
    assert_non_null(px);
    for (int i = 0; i < W * H * 3; i++)
        px[i] = 1.0f;
    px[(2 * W + 3) * 3 + 0] = NAN;
    px[(5 * W + 9) * 3 + 1] = INFINITY;
    px[(6 * W + 1) * 3 + 2] = -INFINITY;
    sp__texture t = {W, H, 3, px, sizeof(float) * W * H * 3, 0};
    sp__envmap *e = new_env(&t);
    float rot = 0;
    assert_close(sphere_integral(e, 512, 256, pdf_fn, &rot), 1.0, 1e-3);
    /* the NaN texel's centre: the NaN channel gives 0, the others their value */
    sp__v3 L = sp__envmap_eval(e, dir_of_uv(3.5 / W, 1.0 - 2.5 / H), 0, 1);
    assert_true(L.x == 0.0f);
    assert_close(L.y, 1, 1e-5);
    rng r = {4};
    for (int i = 0; i < 20000; i++) {
        sp__v3 d;
        float pdf;
        L = sp__envmap_sample(e, rng_float(&r), rng_float(&r), 0, 1, &d, &pdf);
        assert_true(isfinite(L.x) && isfinite(L.y) && isfinite(L.z) && isfinite(pdf));
    }
    sp__envmap_free(e);
    free(px);

    /* through sp__texture_from_image: such texels become 0 */
    sp__image img = {0};
    img.width = 4;
    img.height = 2;
    img.channels = 3;
    img.pixels = malloc(4 * 2 * 3 * sizeof(float));
    assert_non_null(img.pixels);
    for (int i = 0; i < 24; i++)
        img.pixels[i] = (i == 4) ? NAN : 2.0f;
    assert_int_equal(sp__texture_from_image(&img, &t), SP_OK);
    e = new_env(&t);
    L = sp__envmap_eval(e, dir_of_uv(1.5 / 4, 0.75), 0, 1); /* texel (1, 0) */
    assert_true(L.x == 0 && L.y == 0 && L.z == 0);
    sp__envmap_free(e);
    sp__texture_free(&t);
}

/* ---- distribution2d ---------------------------------------------------------------- */

static void test_distribution1d(void **state)
{
    (void)state;
    sp__distribution1d d;
    const float f[4] = {1, 0, 3, 0};
    assert_int_equal(sp__distribution1d_init(&d, f, 4), SP_OK);
    assert_close(d.sum, 4, 0);
    assert_close(sp__distribution1d_bin_probability(&d, 0), 0.25, 0);
    assert_close(sp__distribution1d_bin_probability(&d, 1), 0, 0);
    assert_close(sp__distribution1d_bin_probability(&d, 2), 0.75, 0);
    assert_close(sp__distribution1d_bin_probability(&d, 4), 0, 0);
    float pdf;
    int bin;
    float x = sp__distribution1d_sample(&d, 0.1f, &pdf, &bin);
    assert_close(x, 0.1, 1e-7);
    assert_close(pdf, 1.0, 0);
    assert_int_equal(bin, 0);
    x = sp__distribution1d_sample(&d, 0.25f, &pdf, &bin);
    assert_int_equal(bin, 2); /* the empty bin 1 is skipped */
    assert_close(x, 0.5, 1e-7);
    assert_close(pdf, 3.0, 0);
    x = sp__distribution1d_sample(&d, 0.99999f, &pdf, &bin);
    assert_int_equal(bin, 2);
    assert_true(x < 0.75f);
    x = sp__distribution1d_sample(&d, 1.5f, &pdf, &bin); /* clamped */
    assert_int_equal(bin, 2);
    assert_close(sp__distribution1d_pdf(&d, 0.8f), 0, 0);
    assert_close(sp__distribution1d_pdf(&d, 0.6f), 3, 0);
    assert_close(sp__distribution1d_pdf(&d, -1.0f), 1, 0);
    float prob;
    assert_int_equal(sp__distribution1d_sample_discrete(&d, 0.3f, &prob), 2);
    assert_close(prob, 0.75, 0);
    assert_int_equal(sp__distribution1d_sample_discrete(&d, NAN, NULL), 0);
    /* sample -> pdf consistency, and x in the sampled bin */
    rng r = {12};
    for (int i = 0; i < 10000; i++) {
        x = sp__distribution1d_sample(&d, rng_float(&r), &pdf, &bin);
        assert_true(x >= 0 && x < 1);
        assert_true(pdf == sp__distribution1d_pdf(&d, x));
        assert_true(pdf > 0);
    }
    sp__distribution1d_free(&d);
    assert_null(d.cdf);

    /* bad weights count as 0; all 0 gives uniform */
    const float bad[3] = {NAN, -2, INFINITY};
    assert_int_equal(sp__distribution1d_init(&d, bad, 3), SP_OK);
    assert_close(d.sum, 0, 0);
    for (int i = 0; i < 3; i++)
        assert_close(sp__distribution1d_bin_probability(&d, i), 1.0 / 3, 1e-7);
    sp__distribution1d_free(&d);
    assert_int_equal(sp__distribution1d_init(&d, f, 0), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp__distribution1d_init(&d, NULL, 3), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp__distribution1d_init(NULL, f, 3), SP_ERROR_INVALID_ARGUMENT);
    sp__distribution1d_free(NULL);
}

/* The guide table changes nothing: the bin chosen is the largest i with
 * cdf[i] <= u, found here by a scan, for weights with runs of zeros, bins
 * holding most of the weight and tiny ones (the guide entries then span
 * many bins or none). */
static void test_distribution_guide(void **state)
{
    (void)state;
    rng r = {11};
    for (int t = 0; t < 40; t++) {
        int n = 1 + (int)(rng_float(&r) * 300.0f);
        float *f = malloc((size_t)n * sizeof *f);
        assert_non_null(f);
        for (int i = 0; i < n; i++) {
            float x = rng_float(&r);
            f[i] = x < 0.3f ? 0.0f : (x < 0.35f ? 1e4f : (x < 0.4f ? 1e-6f : x));
        }
        sp__distribution1d d;
        assert_int_equal(sp__distribution1d_init(&d, f, n), SP_OK);
        for (int k = 0; k < 2000; k++) {
            float u = k < 1000 ? rng_float(&r) : d.cdf[k % (n + 1)]; /* also exact cdf values */
            if (!(u < 1.0f))
                u = 0x1.fffffep-1f;
            int want = 0;
            for (int i = 0; i < n; i++)
                if (d.cdf[i] <= u)
                    want = i;
            float prob;
            assert_int_equal(sp__distribution1d_sample_discrete(&d, u, &prob), want);
            int bin;
            float x = sp__distribution1d_sample(&d, u, NULL, &bin);
            assert_int_equal(bin, want);
            assert_true(x >= 0.0f && x < 1.0f);
        }
        sp__distribution1d_free(&d);
        free(f);
    }
}

static void test_distribution2d(void **state)
{
    (void)state;
    sp__distribution2d d;
    /* 3 columns, 3 rows; the middle row is empty */
    const float f[9] = {1, 2, 1, 0, 0, 0, 0, 4, 0};
    assert_int_equal(sp__distribution2d_init(&d, f, 3, 3), SP_OK);
    assert_close(d.sum, 8, 0);
    double total = 0;
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 3; i++) {
            total += sp__distribution2d_bin_probability(&d, i, j);
            assert_close(sp__distribution2d_bin_probability(&d, i, j), f[j * 3 + i] / 8.0, 1e-7);
        }
    assert_close(total, 1, 1e-6);
    assert_close(sp__distribution2d_bin_pdf(&d, 1, 2), 0.5 * 9, 1e-5);
    rng r = {13};
    int hits[9] = {0};
    const int n = 80000;
    for (int k = 0; k < n; k++) {
        float xy[2], pdf;
        int col, row;
        sp__distribution2d_sample(&d, rng_float(&r), rng_float(&r), xy, &pdf, &col, &row);
        assert_true(xy[0] >= 0 && xy[0] < 1 && xy[1] >= 0 && xy[1] < 1);
        assert_true(pdf == sp__distribution2d_pdf(&d, xy));
        assert_true(pdf == sp__distribution2d_bin_pdf(&d, col, row));
        assert_int_equal(col, (int)(xy[0] * 3));
        assert_int_equal(row, (int)(xy[1] * 3));
        hits[row * 3 + col]++;
    }
    for (int i = 0; i < 9; i++)
        assert_close((double)hits[i] / n, f[i] / 8.0, 0.01);
    assert_int_equal(hits[3] + hits[4] + hits[5], 0);
    /* the cdfs and their guide tables */
    assert_int_equal(sp__distribution2d_bytes(&d), (3 * 4 + 4) * (sizeof(float) + sizeof(int)));
    sp__distribution2d_free(&d);
    assert_int_equal(sp__distribution2d_bytes(&d), 0);

    /* all zero: uniform */
    const float z[6] = {0};
    assert_int_equal(sp__distribution2d_init(&d, z, 2, 3), SP_OK);
    float xy[2] = {0.7f, 0.2f};
    assert_close(sp__distribution2d_pdf(&d, xy), 1, 1e-6);
    sp__distribution2d_free(&d);

    assert_int_equal(sp__distribution2d_init(&d, f, 0, 3), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp__distribution2d_init(&d, NULL, 3, 3), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp__distribution2d_init(&d, f, 1 << 24, 1), SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(sp__distribution2d_init(&d, f, 1 << 15, 1 << 14), SP_ERROR_OUT_OF_RANGE);
    assert_null(d.conditional);
    sp__distribution2d_free(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_convention),
        cmocka_unit_test(test_eval_known_texels),
        cmocka_unit_test(test_eval_rotation_identity),
        cmocka_unit_test(test_pdf_normalised),
        cmocka_unit_test(test_sample_consistency),
        cmocka_unit_test(test_sample_histogram),
        cmocka_unit_test(test_importance_estimate),
        cmocka_unit_test(test_forest_hdri),
        cmocka_unit_test(test_degenerate_maps),
        cmocka_unit_test(test_bad_arguments),
        cmocka_unit_test(test_non_finite_texels),
        cmocka_unit_test(test_distribution1d),
        cmocka_unit_test(test_distribution_guide),
        cmocka_unit_test(test_distribution2d),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
