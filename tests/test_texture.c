/* test_texture.c - native/src/render/texture.h: Cycles-compatible bilinear lookup
 * (Linear interpolation, Repeat extension), the v flip, the UV transform,
 * channel expansion, sRGB handling and loading. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/image_io.h"
#include "render/texture.h"
#include "testutil.h"

static void assert_close(double a, double b, double tol)
{
    if (!(fabs(a - b) <= tol))
        fail_msg("%.9g != %.9g (tolerance %g)", a, b, tol);
}

static void assert_rgba(const float got[4], float r, float g, float b, float a, double tol)
{
    assert_close(got[0], r, tol);
    assert_close(got[1], g, tol);
    assert_close(got[2], b, tol);
    assert_close(got[3], a, tol);
}

/* A w x h texture, channels c, texel (x, y_top) channel k = f(x, y, k). */
static float value_of(int x, int y, int k)
{
    return (float)(x + 10 * y) + 0.25f * (float)k;
}

static sp__texture make_texture(int w, int h, int c)
{
    sp__image img = {0};
    img.width = w;
    img.height = h;
    img.channels = c;
    img.pixels = malloc((size_t)w * (size_t)h * (size_t)c * sizeof(float));
    assert_non_null(img.pixels);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int k = 0; k < c; k++)
                img.pixels[((size_t)y * (size_t)w + (size_t)x) * (size_t)c + (size_t)k] =
                    value_of(x, y, k);
    sp__texture t;
    assert_int_equal(sp__texture_from_image(&img, &t), SP_OK);
    assert_null(img.pixels); /* ownership taken */
    assert_int_equal(img.width, 0);
    return t;
}

/* Blender uv of the centre of texel (x, y_top). */
static void centre_uv(const sp__texture *t, double x, double y_top, float uv[2])
{
    uv[0] = (float)((x + 0.5) / t->width);
    uv[1] = (float)(1.0 - (y_top + 0.5) / t->height);
}

static void test_texel_centres(void **state)
{
    (void)state;
    sp__texture t = make_texture(5, 3, 4);
    assert_int_equal(t.bytes, 5 * 3 * 4 * sizeof(float));
    assert_int_equal(t.srgb_encoded, 0);
    for (int y = 0; y < 3; y++)
        for (int x = 0; x < 5; x++) {
            float uv[2], o[4];
            centre_uv(&t, x, y, uv);
            sp__texture_lookup(&t, NULL, uv, o);
            assert_rgba(o, value_of(x, y, 0), value_of(x, y, 1), value_of(x, y, 2),
                        value_of(x, y, 3), 2e-5);
            float e[4];
            sp__texture_texel(&t, x, y, e);
            assert_rgba(e, value_of(x, y, 0), value_of(x, y, 1), value_of(x, y, 2),
                        value_of(x, y, 3), 0);
        }
    sp__texture_free(&t);
    assert_null(t.texels);
    sp__texture_free(&t); /* twice is fine */
    sp__texture_free(NULL);
}

static void test_v_flip(void **state)
{
    (void)state;
    /* v = 0 is the bottom of the image, i.e. the LAST row of our texels */
    sp__texture t = make_texture(4, 4, 1);
    float o[4];
    float bottom_left[2] = {0.125f, 0.125f};
    sp__texture_lookup(&t, NULL, bottom_left, o);
    assert_close(o[0], value_of(0, 3, 0), 1e-5);
    float top_left[2] = {0.125f, 0.875f};
    sp__texture_lookup(&t, NULL, top_left, o);
    assert_close(o[0], value_of(0, 0, 0), 1e-5);
    float top_right[2] = {0.875f, 0.875f};
    sp__texture_lookup(&t, NULL, top_right, o);
    assert_close(o[0], value_of(3, 0, 0), 1e-5);
    sp__texture_free(&t);
}

static void test_midpoints(void **state)
{
    (void)state;
    sp__texture t = make_texture(4, 4, 3);
    float uv[2], o[4];
    /* halfway between texel (1, 2) and (2, 2) */
    centre_uv(&t, 1.5, 2, uv);
    sp__texture_lookup(&t, NULL, uv, o);
    assert_close(o[0], 0.5 * (value_of(1, 2, 0) + value_of(2, 2, 0)), 1e-5);
    assert_close(o[2], 0.5 * (value_of(1, 2, 2) + value_of(2, 2, 2)), 1e-5);
    assert_close(o[3], 1.0, 0);
    /* halfway between rows 1 and 2 */
    centre_uv(&t, 1, 1.5, uv);
    sp__texture_lookup(&t, NULL, uv, o);
    assert_close(o[0], 0.5 * (value_of(1, 1, 0) + value_of(1, 2, 0)), 1e-5);
    /* the centre of four texels */
    centre_uv(&t, 0.5, 0.5, uv);
    sp__texture_lookup(&t, NULL, uv, o);
    double avg = 0.25 * (value_of(0, 0, 1) + value_of(1, 0, 1) + value_of(0, 1, 1) +
                         value_of(1, 1, 1));
    assert_close(o[1], avg, 1e-5);
    /* a quarter of the way: weights 0.75 / 0.25 */
    centre_uv(&t, 2.25, 3, uv);
    sp__texture_lookup(&t, NULL, uv, o);
    assert_close(o[0], 0.75 * value_of(2, 3, 0) + 0.25 * value_of(3, 3, 0), 1e-5);
    sp__texture_free(&t);
}

static void test_repeat(void **state)
{
    (void)state;
    sp__texture t = make_texture(4, 3, 1);
    float o[4], p[4];
    /* u = 0: halfway between the last and the first column */
    float left_edge[2] = {0.0f, (float)(1.0 - 0.5 / 3)}; /* top row centre */
    sp__texture_lookup(&t, NULL, left_edge, o);
    assert_close(o[0], 0.5 * (value_of(3, 0, 0) + value_of(0, 0, 0)), 1e-5);
    /* v = 1 (top edge): halfway between the top and the bottom row */
    float top_edge[2] = {0.125f, 1.0f};
    sp__texture_lookup(&t, NULL, top_edge, o);
    assert_close(o[0], 0.5 * (value_of(0, 0, 0) + value_of(0, 2, 0)), 1e-5);
    float bottom_edge[2] = {0.125f, 0.0f};
    sp__texture_lookup(&t, NULL, bottom_edge, p);
    assert_close(p[0], o[0], 1e-5);
    /* periodic: integer shifts give the same values */
    const float base[2] = {0.3f, 0.7f};
    sp__texture_lookup(&t, NULL, base, o);
    const float shifts[][2] = {{1, 0}, {-1, 0}, {0, 2}, {-3, -5}, {7, 11}};
    for (size_t i = 0; i < sizeof shifts / sizeof shifts[0]; i++) {
        float uv[2] = {base[0] + shifts[i][0], base[1] + shifts[i][1]};
        sp__texture_lookup(&t, NULL, uv, p);
        assert_close(p[0], o[0], 1e-4);
    }
    /* far away and non-finite coordinates stay defined */
    float far[2] = {1e12f, -3e15f};
    sp__texture_lookup(&t, NULL, far, p);
    assert_true(isfinite(p[0]));
    float bad[2] = {NAN, INFINITY};
    sp__texture_lookup(&t, NULL, bad, p);
    assert_true(isfinite(p[0]));
    sp__texture_free(&t);
}

static sp_texture_ref make_ref(float sx, float sy, float ox, float oy, float rot)
{
    sp_texture_ref r;
    memset(&r, 0, sizeof r);
    r.file = "x.png";
    r.colorspace = SP_COLORSPACE_LINEAR;
    r.scale[0] = sx;
    r.scale[1] = sy;
    r.offset[0] = ox;
    r.offset[1] = oy;
    r.rotation = rot;
    return r;
}

static void lookup_at(const sp__texture *t, float u, float v, float o[4])
{
    float uv[2] = {u, v};
    sp__texture_lookup(t, NULL, uv, o);
}

static void test_uv_transform(void **state)
{
    (void)state;
    sp__texture t = make_texture(8, 6, 3);
    const float pts[][2] = {{0.1f, 0.2f}, {0.37f, 0.81f}, {0.9f, 0.05f}, {0.5f, 0.5f}};
    for (size_t i = 0; i < sizeof pts / sizeof pts[0]; i++) {
        float u = pts[i][0], v = pts[i][1], o[4], e[4];
        /* identity */
        sp_texture_ref id = make_ref(1, 1, 0, 0, 0);
        sp__texture_lookup(&t, &id, pts[i], o);
        lookup_at(&t, u, v, e);
        assert_rgba(o, e[0], e[1], e[2], e[3], 0);
        /* scale */
        sp_texture_ref s = make_ref(2, 3, 0, 0, 0);
        sp__texture_lookup(&t, &s, pts[i], o);
        lookup_at(&t, 2 * u, 3 * v, e);
        assert_rgba(o, e[0], e[1], e[2], e[3], 1e-5);
        /* offset */
        sp_texture_ref off = make_ref(1, 1, 0.25f, -0.125f, 0);
        sp__texture_lookup(&t, &off, pts[i], o);
        lookup_at(&t, u + 0.25f, v - 0.125f, e);
        assert_rgba(o, e[0], e[1], e[2], e[3], 1e-5);
        /* rotation 90 degrees counter-clockwise: (u, v) -> (-v, u) */
        sp_texture_ref r90 = make_ref(1, 1, 0, 0, 90);
        sp__texture_lookup(&t, &r90, pts[i], o);
        lookup_at(&t, -v, u, e);
        assert_rgba(o, e[0], e[1], e[2], e[3], 1e-4);
        /* all together: uv' = R(30) (uv * (2, 0.5)) + (0.1, 0.3) */
        sp_texture_ref all = make_ref(2, 0.5f, 0.1f, 0.3f, 30);
        sp__texture_lookup(&t, &all, pts[i], o);
        double c = cos(3.14159265358979323846 / 6), sn = sin(3.14159265358979323846 / 6), su = 2 * u, sv = 0.5 * v;
        lookup_at(&t, (float)(c * su - sn * sv + 0.1), (float)(sn * su + c * sv + 0.3), e);
        assert_rgba(o, e[0], e[1], e[2], e[3], 1e-3);
    }
    /* a negative scale mirrors: u -> -u */
    sp_texture_ref m = make_ref(-1, 1, 0, 0, 0);
    float o[4], e[4], p[2] = {0.3f, 0.6f};
    sp__texture_lookup(&t, &m, p, o);
    lookup_at(&t, -0.3f, 0.6f, e);
    assert_rgba(o, e[0], e[1], e[2], e[3], 0);
    sp__texture_free(&t);
}

static void test_channel_expansion(void **state)
{
    (void)state;
    float uv[2], o[4];
    sp__texture g = make_texture(2, 2, 1);
    centre_uv(&g, 1, 0, uv);
    sp__texture_lookup(&g, NULL, uv, o);
    float v = value_of(1, 0, 0);
    assert_rgba(o, v, v, v, 1, 1e-5);
    sp__texture_free(&g);

    sp__texture ga = make_texture(2, 2, 2);
    centre_uv(&ga, 0, 1, uv);
    sp__texture_lookup(&ga, NULL, uv, o);
    v = value_of(0, 1, 0);
    assert_rgba(o, v, v, v, value_of(0, 1, 1), 1e-5);
    sp__texture_free(&ga);

    sp__texture rgb = make_texture(2, 2, 3);
    centre_uv(&rgb, 1, 1, uv);
    sp__texture_lookup(&rgb, NULL, uv, o);
    assert_rgba(o, value_of(1, 1, 0), value_of(1, 1, 1), value_of(1, 1, 2), 1, 1e-5);
    sp__texture_free(&rgb);

    /* missing texture: Cycles' magenta */
    sp__texture none;
    memset(&none, 0, sizeof none);
    sp__texture_lookup(&none, NULL, uv, o);
    assert_rgba(o, 1, 0, 1, 1, 0);
    sp__texture_lookup(NULL, NULL, uv, o);
    assert_rgba(o, 1, 0, 1, 1, 0);
}

static void test_non_finite(void **state)
{
    (void)state;
    sp__image img = {0};
    img.width = 2;
    img.height = 1;
    img.channels = 3;
    img.pixels = malloc(6 * sizeof(float));
    assert_non_null(img.pixels);
    float src[6] = {1.0f, NAN, 2.0f, 3.0f, 4.0f, INFINITY};
    memcpy(img.pixels, src, sizeof src);
    sp__texture t;
    assert_int_equal(sp__texture_from_image(&img, &t), SP_OK);
    for (int i = 0; i < 6; i++)
        assert_true(t.texels[i] == 0.0f); /* the whole texel is zeroed */
    sp__texture_free(&t);
}

static void test_bad_images(void **state)
{
    (void)state;
    sp__texture t;
    float px[4] = {0};
    sp__image img = {.width = 1, .height = 1, .channels = 5, .pixels = px};
    assert_int_equal(sp__texture_from_image(&img, &t), SP_ERROR_INVALID_ARGUMENT);
    assert_ptr_equal(img.pixels, px); /* left untouched */
    assert_null(t.texels);
    img.channels = 1;
    img.width = 0;
    assert_int_equal(sp__texture_from_image(&img, &t), SP_ERROR_INVALID_ARGUMENT);
    img.width = 1;
    img.pixels = NULL;
    assert_int_equal(sp__texture_from_image(&img, &t), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp__texture_from_image(NULL, &t), SP_ERROR_INVALID_ARGUMENT);
    img.pixels = px;
    assert_int_equal(sp__texture_from_image(&img, NULL), SP_ERROR_INVALID_ARGUMENT);
    img.width = 1 << 15;
    img.height = 1 << 14; /* 2^29 pixels */
    assert_int_equal(sp__texture_from_image(&img, &t), SP_ERROR_OUT_OF_RANGE);

    char *err = NULL;
    assert_int_equal(sp__texture_load(SP_SOURCE_DIR "/no/such/file.png", SP_COLORSPACE_SRGB, &t,
                                      &err),
                     SP_ERROR_IO);
    assert_non_null(err);
    assert_non_null(strstr(err, "file.png"));
    free(err);
    assert_null(t.texels);
    err = NULL;
    assert_int_not_equal(sp__texture_load(SP_SOURCE_DIR "/tests/fixtures/images/garbage.png",
                                          SP_COLORSPACE_SRGB, &t, &err),
                         SP_OK);
    assert_non_null(err);
    free(err);
    assert_int_equal(sp__texture_load(NULL, SP_COLORSPACE_SRGB, &t, NULL),
                     SP_ERROR_INVALID_ARGUMENT);
}

/* An 8-bit sRGB PNG is filtered encoded and decoded after, like Cycles. */
static void test_srgb_png(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    assert_non_null(dir);
    char path[4096];
    snprintf(path, sizeof path, "%s/t.png", dir);
    /* 2 x 1: black and white (linear 0 and 1 encode to 0 and 255) */
    const float px[6] = {0, 0, 0, 1, 1, 1};
    char *err = NULL;
    assert_int_equal(sp__png_write(path, px, 2, 1, 3, 8, 1, &err), SP_OK);
    sp__texture t;
    assert_int_equal(sp__texture_load(path, SP_COLORSPACE_SRGB, &t, &err), SP_OK);
    assert_null(err);
    assert_int_equal(t.srgb_encoded, 1);
    assert_int_equal(t.width, 2);
    float o[4];
    lookup_at(&t, 0.25f, 0.5f, o);
    assert_rgba(o, 0, 0, 0, 1, 1e-6);
    lookup_at(&t, 0.75f, 0.5f, o);
    assert_rgba(o, 1, 1, 1, 1, 1e-6);
    /* halfway: decode(0.5) = 0.21404, not 0.5 */
    lookup_at(&t, 0.5f, 0.5f, o);
    assert_close(o[0], pow((0.5 + 0.055) / 1.055, 2.4), 1e-5);
    sp__texture_free(&t);
    /* the same file as data: linear filtering */
    assert_int_equal(sp__texture_load(path, SP_COLORSPACE_LINEAR, &t, &err), SP_OK);
    assert_int_equal(t.srgb_encoded, 0);
    lookup_at(&t, 0.5f, 0.5f, o);
    assert_close(o[0], 0.5, 1e-6);
    sp__texture_free(&t);
    tu_rmtree(dir);
    free(dir);
}

/* A bundled texture: texel centres give sp__image_read's decoded values. */
static void test_bundled_png(void **state)
{
    (void)state;
    const char *path = SP_SOURCE_DIR "/materials_db/textures/wood_grain_albedo.png";
    sp__texture t;
    char *err = NULL;
    assert_int_equal(sp__texture_load(path, SP_COLORSPACE_SRGB, &t, &err), SP_OK);
    assert_int_equal(t.srgb_encoded, 1);
    sp__image ref = {0};
    assert_int_equal(sp__image_read(path, SP_COLORSPACE_SRGB, &ref, &err), SP_OK);
    assert_int_equal(ref.width, t.width);
    assert_int_equal(ref.channels, t.channels);
    for (int y = 0; y < t.height; y += 37)
        for (int x = 0; x < t.width; x += 29) {
            float uv[2], o[4];
            centre_uv(&t, x, y, uv);
            sp__texture_lookup(&t, NULL, uv, o);
            const float *p = ref.pixels + ((size_t)y * (size_t)ref.width + (size_t)x) * 3;
            assert_rgba(o, p[0], p[1], p[2], 1, 1e-5);
            sp__texture_texel(&t, x, y, o);
            assert_rgba(o, p[0], p[1], p[2], 1, 1e-6);
        }
    sp__image_free(&ref);
    sp__texture_free(&t);
    /* a float file asked as sRGB stays linear */
    assert_int_equal(sp__texture_load(SP_SOURCE_DIR "/materials_db/hdri/studio.exr",
                                      SP_COLORSPACE_SRGB, &t, &err),
                     SP_OK);
    assert_int_equal(t.srgb_encoded, 0);
    sp__texture_free(&t);
}

/* MIRROR (Blender 3.5's extension, not in the 3.4 oracle of
 * tests/geom_nodes.py, which checks the other modes against Cycles): inside
 * [0, 1]^2 it is REPEAT; it is even about u = 0 and v = 0 and 2-periodic, so
 * outside it is the image mirrored every other period; for every
 * interpolation. */
static void test_mirror(void **state)
{
    (void)state;
    sp__texture t = make_texture(12, 8, 4);
    for (int interp = SP__TEX_LINEAR; interp <= SP__TEX_CUBIC; interp++)
        for (int i = 0; i < 200; i++) {
            float u = (float)(i % 20) / 20.0f + 0.013f, v = (float)(i / 20) / 10.0f + 0.021f;
            float a[4], b[4];
            if (interp == SP__TEX_CLOSEST ||
                (u > 2.0f / 12 && u < 1 - 2.0f / 12 && v > 2.0f / 8 && v < 1 - 2.0f / 8)) {
                /* two texels from the edges the filters see no texel outside */
                sp__texture_sample(&t, u, v, interp, SP__TEX_MIRROR, a);
                sp__texture_sample(&t, u, v, interp, SP__TEX_REPEAT, b);
                for (int k = 0; k < 4; k++)
                    assert_close(a[k], b[k], 1e-5);
            }
            sp__texture_sample(&t, u, v, interp, SP__TEX_MIRROR, a);
            const float us[3] = {-u, u + 2.0f, 2.0f - u}, vs[3] = {-v, v - 2.0f, 2.0f - v};
            for (int m = 0; m < 3; m++) {
                sp__texture_sample(&t, us[m], v, interp, SP__TEX_MIRROR, b);
                for (int k = 0; k < 4; k++)
                    assert_close(a[k], b[k], 1e-4);
                sp__texture_sample(&t, u, vs[m], interp, SP__TEX_MIRROR, b);
                for (int k = 0; k < 4; k++)
                    assert_close(a[k], b[k], 1e-4);
            }
        }
    /* the texel just outside the left edge is the first texel (not the last) */
    float a[4], b[4];
    sp__texture_sample(&t, -0.5f / 12.0f, 0.5f, SP__TEX_CLOSEST, SP__TEX_MIRROR, a);
    sp__texture_sample(&t, 0.5f / 12.0f, 0.5f, SP__TEX_CLOSEST, SP__TEX_REPEAT, b);
    for (int k = 0; k < 4; k++)
        assert_close(a[k], b[k], 0);
    sp__texture_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_texel_centres),
        cmocka_unit_test(test_v_flip),
        cmocka_unit_test(test_midpoints),
        cmocka_unit_test(test_repeat),
        cmocka_unit_test(test_uv_transform),
        cmocka_unit_test(test_channel_expansion),
        cmocka_unit_test(test_non_finite),
        cmocka_unit_test(test_bad_images),
        cmocka_unit_test(test_srgb_png),
        cmocka_unit_test(test_bundled_png),
        cmocka_unit_test(test_mirror),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
