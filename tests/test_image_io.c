/* test_image_io.c - image reading, PNG writing (image_io.h, OpenImageIO) and
 * EXR writing (exr.h, OpenEXRCore).  Written files are read back through
 * OpenImageIO (which reads EXR with the OpenEXR C++ library, not with the
 * OpenEXRCore code that wrote them) and through `oiiotool`. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "io/exr.h"
#include "io/image_io.h"
#include "base/internal.h"
#include "testutil.h"

/* --- helpers ------------------------------------------------------------- */

static char *join(const char *dir, const char *name)
{
    char *p = sp__path_join(dir, name);
    assert_non_null(p);
    return p;
}

static int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Number of entries of dir (other than . and ..), and of those that look
 * like temporary files of an atomic write. */
static int count_entries(const char *dir, int *tmp_files)
{
    DIR *d = opendir(dir);
    assert_non_null(d);
    int n = 0, t = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        n++;
        if (strstr(e->d_name, ".tmp-"))
            t++;
    }
    closedir(d);
    if (tmp_files)
        *tmp_files = t;
    return n;
}

/* The status is `want`, and the message names the file first:
 * "PATH: ...", and contains `needle` (when not NULL).  Frees the message
 * and sets *errp to NULL.  (A pointer, so that it is read after the call
 * that fills it: argument evaluation order is unspecified.) */
static void expect_error(sp_status got, sp_status want, char **errp, const char *path,
                         const char *needle)
{
    char *err = *errp;
    if (got != want || !err || strncmp(err, path, strlen(path)) != 0 ||
        strncmp(err + strlen(path), ": ", 2) != 0 || (needle && !strstr(err, needle)))
        fprintf(stderr, "status %s (want %s), message: %s\n", sp_status_string(got),
                sp_status_string(want), err ? err : "(none)");
    assert_int_equal(got, want);
    assert_non_null(err);
    assert_int_equal(strncmp(err, path, strlen(path)), 0);
    assert_int_equal(strncmp(err + strlen(path), ": ", 2), 0);
    if (needle)
        assert_non_null(strstr(err, needle));
    free(err);
    *errp = NULL;
}

static void copy_truncated(const char *src, const char *dst, double fraction)
{
    size_t len = 0;
    char *data = tu_read(src, &len);
    assert_non_null(data);
    FILE *f = fopen(dst, "wb");
    assert_non_null(f);
    size_t n = (size_t)((double)len * fraction);
    assert_int_equal(fwrite(data, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
    free(data);
}

static int same_bits(float a, float b)
{
    return memcmp(&a, &b, sizeof a) == 0;
}

static float half_round(float v)
{
    return sp__half_to_float(sp__float_to_half(v));
}

/* 1 when the PNG file holds a chunk of that type (e.g. "sRGB"), 0 if not. */
static int png_has_chunk(const char *path, const char *type)
{
    size_t len = 0;
    unsigned char *d = (unsigned char *)tu_read(path, &len);
    assert_non_null(d);
    assert_true(len >= 8 && memcmp(d, "\x89PNG\r\n\x1a\n", 8) == 0);
    int found = 0;
    size_t i = 8;
    while (i + 8 <= len) {
        size_t n = ((size_t)d[i] << 24) | ((size_t)d[i + 1] << 16) | ((size_t)d[i + 2] << 8) |
                   d[i + 3];
        if (memcmp(d + i + 4, type, 4) == 0)
            found = 1;
        if (n > len - i - 8)
            break;
        i += 12 + n;
    }
    free(d);
    return found;
}

#ifndef SP_OIIOTOOL
#define SP_OIIOTOOL "oiiotool"
#endif

/* Run `oiiotool ARGS` (fmt: the arguments, with one %s for path); it must
 * succeed.  Returns its output (owned). */
static char *run_ok(const char *fmt, const char *path)
{
    char args[4096], cmd[8192];
    snprintf(args, sizeof args, fmt, path);
    snprintf(cmd, sizeof cmd, "'%s' %s", SP_OIIOTOOL, args);
    char *out = NULL;
    int rc = tu_run(cmd, &out);
    if (rc != 0)
        fprintf(stderr, "%s: exit %d\n%s\n", cmd, rc, out ? out : "");
    assert_int_equal(rc, 0);
    assert_non_null(out);
    return out;
}

/* --- sRGB ---------------------------------------------------------------- */

static void test_srgb_curve(void **state)
{
    (void)state;
    assert_true(sp__srgb_to_linear(0.0f) == 0.0f);
    assert_true(sp__srgb_to_linear(1.0f) == 1.0f);
    assert_true(sp__linear_to_srgb(0.0f) == 0.0f);
    assert_true(fabsf(sp__linear_to_srgb(1.0f) - 1.0f) < 1e-6f);
    /* the two pieces meet at 0.04045 <-> 0.0031308 */
    assert_true(fabs(sp__srgb_to_linear(0.04045f) - 0.04045 / 12.92) < 1e-9);
    assert_true(fabs(sp__linear_to_srgb(0.0031308f) - 0.04045) < 1e-6);
    /* 0.5 linear is code 188 of 255 (187.52 before rounding) */
    assert_true(fabs(sp__linear_to_srgb(0.5f) * 255.0 - 187.516) < 0.01);
    assert_true(fabs(sp__srgb_to_linear(188.0f / 255.0f) - 0.502886) < 1e-5);
    assert_true(fabs(sp__srgb_to_linear(0.5f) - 0.214041) < 1e-5);
    for (int i = 0; i <= 1000; i++) {
        float l = (float)i / 1000.0f;
        assert_true(fabsf(sp__srgb_to_linear(sp__linear_to_srgb(l)) - l) < 2e-6f);
    }
}

/* --- half ---------------------------------------------------------------- */

static void test_half(void **state)
{
    (void)state;
    assert_int_equal(sp__float_to_half(0.0f), 0x0000);
    assert_int_equal(sp__float_to_half(-0.0f), 0x8000);
    assert_int_equal(sp__float_to_half(1.0f), 0x3c00);
    assert_int_equal(sp__float_to_half(-2.0f), 0xc000);
    assert_int_equal(sp__float_to_half(1.0f / 3.0f), 0x3555);
    assert_int_equal(sp__float_to_half(65504.0f), 0x7bff);
    assert_int_equal(sp__float_to_half(65519.0f), 0x7bff);
    assert_int_equal(sp__float_to_half(65520.0f), 0x7c00);
    assert_int_equal(sp__float_to_half(1e10f), 0x7c00);
    assert_int_equal(sp__float_to_half(-INFINITY), 0xfc00);
    assert_int_equal(sp__float_to_half(0x1p-14f), 0x0400);     /* smallest normal */
    assert_int_equal(sp__float_to_half(0x1p-24f), 0x0001);     /* smallest subnormal */
    assert_int_equal(sp__float_to_half(0x1p-25f), 0x0000);     /* tie: to even */
    assert_int_equal(sp__float_to_half(0x1.8p-24f), 0x0002);   /* tie: to even */
    assert_int_equal(sp__float_to_half(0x1.000002p-25f), 0x0001);
    assert_int_equal(sp__float_to_half(1.0f + 0x1p-11f), 0x3c00);          /* tie: even */
    assert_int_equal(sp__float_to_half(1.0f + 0x1p-11f + 0x1p-20f), 0x3c01);
    uint16_t nan = sp__float_to_half(NAN);
    assert_true((nan & 0x7c00) == 0x7c00 && (nan & 0x3ff) != 0);
    assert_true(isnan(sp__half_to_float(nan)));
    /* every non-NaN half survives half -> float -> half */
    for (uint32_t h = 0; h < 65536; h++) {
        float f = sp__half_to_float((uint16_t)h);
        if (isnan(f)) {
            assert_true(((h >> 10) & 0x1f) == 0x1f);
            continue;
        }
        assert_int_equal(sp__float_to_half(f), h);
    }
#if defined(__FLT16_MAX__)
    /* against the compiler's own conversion, over a spread of float bits */
    for (uint64_t i = 0; i < UINT64_C(0x100000000); i += 4093) {
        uint32_t bits = (uint32_t)i;
        float f;
        memcpy(&f, &bits, sizeof f);
        _Float16 ref = (_Float16)f;
        uint16_t rb;
        memcpy(&rb, &ref, sizeof rb);
        uint16_t mine = sp__float_to_half(f);
        if (isnan(f)) {
            assert_true(isnan(sp__half_to_float(mine)));
            continue;
        }
        if (mine != rb)
            fprintf(stderr, "float bits %08x: half %04x, compiler %04x\n",
                    (unsigned)bits, mine, rb);
        assert_int_equal(mine, rb);
        assert_true(same_bits(sp__half_to_float(mine), (float)ref));
    }
#endif
}

/* --- PNG ----------------------------------------------------------------- */

static void test_png8_srgb_round_trip(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *path = join(dir, "gradient.png");
    enum { W = 256, H = 4 };
    static float px[W * H * 3];
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++)
            for (int c = 0; c < 3; c++)
                px[(y * W + x) * 3 + c] = (float)x / (W - 1) * (c + 1) / 3.0f;
    px[0] = 0.5f; /* pixel (0,0) R: the known point */
    char *err = NULL;
    assert_int_equal(sp__png_write(path, px, W, H, 3, 8, 1, &err), SP_OK);
    assert_null(err);

    int w = 0, h = 0, ch = 0;
    assert_int_equal(sp__image_info(path, &w, &h, &ch, &err), SP_OK);
    assert_int_equal(w, W);
    assert_int_equal(h, H);
    assert_int_equal(ch, 3);

    sp__image img = {0};
    assert_int_equal(sp__image_read(path, SP_COLORSPACE_SRGB, &img, &err), SP_OK);
    assert_null(err);
    assert_int_equal(img.width, W);
    assert_int_equal(img.height, H);
    assert_int_equal(img.channels, 3);
    /* half a code step in sRGB, through the decode slope (at most 2.28) */
    const double tol = 2.28 * 0.5 / 255.0 + 1e-6;
    for (int i = 0; i < W * H * 3; i++)
        assert_true(fabs(img.pixels[i] - px[i]) <= tol);
    assert_true(fabs(img.pixels[0] - sp__srgb_to_linear(188.0f / 255.0f)) < 1e-7);
    sp__image_free(&img);
    assert_null(img.pixels);
    sp__image_free(&img); /* twice is fine */

    /* the codes as stored: read without decoding */
    assert_int_equal(sp__image_read(path, SP_COLORSPACE_LINEAR, &img, &err), SP_OK);
    assert_true(img.pixels[0] == (float)(188.0 / 255.0));
    for (int i = 0; i < W * H * 3; i++) {
        double code = img.pixels[i] * 255.0;
        assert_true(fabs(code - floor(code + 0.5)) < 1e-3);
        double want = floor(sp__linear_to_srgb(px[i]) * 255.0 + 0.5);
        assert_true(fabs(code - want) < 1e-3);
    }
    sp__image_free(&img);

    /* tagged sRGB in the file */
    char *out = run_ok("--info -v '%s'", path);
    assert_non_null(strstr(out, "3 channel, uint8 png"));
    free(out);
    assert_int_equal(png_has_chunk(path, "sRGB"), 1);

    /* deterministic bytes */
    char *path2 = join(dir, "again.png");
    assert_int_equal(sp__png_write(path2, px, W, H, 3, 8, 1, &err), SP_OK);
    size_t n1 = 0, n2 = 0;
    char *b1 = tu_read(path, &n1), *b2 = tu_read(path2, &n2);
    assert_non_null(b1);
    assert_non_null(b2);
    assert_int_equal(n1, n2);
    assert_memory_equal(b1, b2, n1);
    free(b1);
    free(b2);
    int tmp = 0;
    assert_int_equal(count_entries(dir, &tmp), 2);
    assert_int_equal(tmp, 0);

    free(path2);
    free(path);
    tu_rmtree(dir);
    free(dir);
}

static void test_png_alpha_and_channels(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *path = join(dir, "rgba.png");
    /* 2 x 1: alpha is quantised, not sRGB-coded; colour is not divided by
     * alpha (straight alpha as given), even where alpha is 0 */
    const float px[8] = {0.5f, 0.25f, 1.0f, 0.5f, 0.2f, 0.4f, 0.6f, 0.0f};
    char *err = NULL;
    assert_int_equal(sp__png_write(path, px, 2, 1, 4, 8, 1, &err), SP_OK);
    sp__image img = {0};
    assert_int_equal(sp__image_read(path, SP_COLORSPACE_LINEAR, &img, &err), SP_OK);
    assert_int_equal(img.channels, 4);
    assert_true(img.pixels[3] == (float)(128.0 / 255.0));
    assert_true(img.pixels[7] == 0.0f);
    assert_true(img.pixels[0] == (float)(188.0 / 255.0));
    assert_true(img.pixels[4] > 0.4f); /* sRGB code of 0.2, kept at alpha 0 */
    sp__image_free(&img);
    assert_int_equal(sp__image_read(path, SP_COLORSPACE_SRGB, &img, &err), SP_OK);
    assert_true(img.pixels[3] == (float)(128.0 / 255.0)); /* alpha not decoded */
    assert_true(fabsf(img.pixels[4] - 0.2f) < 0.005f);
    sp__image_free(&img);

    /* channel conversions */
    assert_int_equal(sp__image_read_channels(path, SP_COLORSPACE_SRGB, 3, &img, &err), SP_OK);
    assert_int_equal(img.channels, 3);
    assert_true(fabsf(img.pixels[3] - 0.2f) < 0.005f);
    sp__image_free(&img);
    assert_int_equal(sp__image_read_channels(path, SP_COLORSPACE_LINEAR, 2, &img, &err), SP_OK);
    assert_int_equal(img.channels, 2);
    assert_true(img.pixels[0] == (float)(188.0 / 255.0));
    assert_true(img.pixels[1] == (float)(128.0 / 255.0));
    sp__image_free(&img);
    assert_int_equal(sp__image_read_channels(path, SP_COLORSPACE_LINEAR, 1, &img, &err), SP_OK);
    assert_int_equal(img.channels, 1);
    assert_true(img.pixels[0] == (float)(188.0 / 255.0));
    sp__image_free(&img);

    char *gray = join(dir, "gray.png");
    const float g[2] = {0.25f, 1.0f};
    assert_int_equal(sp__png_write(gray, g, 2, 1, 1, 8, 0, &err), SP_OK);
    assert_int_equal(sp__image_read_channels(gray, SP_COLORSPACE_LINEAR, 4, &img, &err), SP_OK);
    assert_int_equal(img.channels, 4);
    const float want[8] = {64.0f / 255.0f, 64.0f / 255.0f, 64.0f / 255.0f, 1.0f,
                           1.0f, 1.0f, 1.0f, 1.0f};
    for (int i = 0; i < 8; i++)
        assert_true(img.pixels[i] == want[i]);
    sp__image_free(&img);
    assert_int_equal(sp__image_read_channels(gray, SP_COLORSPACE_LINEAR, 5, &img, &err),
                     SP_ERROR_INVALID_ARGUMENT);
    free(err);

    free(gray);
    free(path);
    tu_rmtree(dir);
    free(dir);
}

static void test_png16(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *path = join(dir, "linear16.png");
    enum { W = 300, H = 2 };
    static float px[W * H];
    for (int i = 0; i < W * H; i++)
        px[i] = (float)i / (W * H - 1);
    px[1] = -1.0f; /* clamped */
    px[2] = 7.0f;
    px[3] = NAN;
    char *err = NULL;
    assert_int_equal(sp__png_write(path, px, W, H, 1, 16, 0, &err), SP_OK);
    sp__image img = {0};
    assert_int_equal(sp__image_read(path, SP_COLORSPACE_SRGB, &img, &err), SP_OK);
    assert_int_equal(img.channels, 1);
    /* linear data (no sRGB tag asked): the codes, decoded by the caller's
     * choice; read LINEAR to get them back */
    sp__image_free(&img);
    assert_int_equal(sp__image_read(path, SP_COLORSPACE_LINEAR, &img, &err), SP_OK);
    assert_true(img.pixels[1] == 0.0f);
    assert_true(img.pixels[2] == 1.0f);
    assert_true(img.pixels[3] == 0.0f);
    for (int i = 4; i < W * H; i++)
        assert_true(fabs(img.pixels[i] - px[i]) <= 0.5 / 65535.0 + 1e-7);
    sp__image_free(&img);
    char *out = run_ok("--info '%s'", path);
    assert_non_null(strstr(out, "1 channel, uint16 png"));
    free(out);
    free(path);
    tu_rmtree(dir);
    free(dir);
}

static void test_png_u16_ids(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *path = join(dir, "ids.png");
    enum { W = 97, H = 31 };
    static uint16_t ids[W * H];
    for (int i = 0; i < W * H; i++)
        ids[i] = (uint16_t)(i * 40503u);
    ids[0] = 0;
    ids[1] = 1;
    ids[2] = 65535;
    char *err = NULL;
    assert_int_equal(sp__png_write_u16(path, ids, W, H, &err), SP_OK);
    assert_null(err);

    uint32_t *back = NULL;
    int w = 0, h = 0;
    assert_int_equal(sp__image_read_ids(path, NULL, &back, &w, &h, &err), SP_OK);
    assert_int_equal(w, W);
    assert_int_equal(h, H);
    for (int i = 0; i < W * H; i++)
        assert_int_equal(back[i], ids[i]);
    free(back);

    /* as float, read LINEAR (SRGB would decode the codes as colour):
     * id / 65535, exactly recoverable */
    sp__image img = {0};
    assert_int_equal(sp__image_read(path, SP_COLORSPACE_LINEAR, &img, &err), SP_OK);
    assert_int_equal(img.channels, 1);
    for (int i = 0; i < W * H; i++)
        assert_int_equal((long)floor(img.pixels[i] * 65535.0 + 0.5), ids[i]);
    sp__image_free(&img);

    char *out = run_ok("--info -v '%s'", path);
    assert_non_null(strstr(out, "1 channel, uint16 png"));
    free(out);
    /* no colour chunk (OIIO reports PNGs without one as sRGB anyway) */
    assert_int_equal(png_has_chunk(path, "sRGB"), 0);
    assert_int_equal(png_has_chunk(path, "gAMA"), 0);
    free(path);
    tu_rmtree(dir);
    free(dir);
}

/* JPEG, 16-bit and float TIFF, Radiance HDR: made by oiiotool, read here. */
static void test_other_formats(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *jpg = join(dir, "a.jpg"), *t16 = join(dir, "b.tif"), *tf = join(dir, "c.tif"),
         *hdr = join(dir, "d.hdr");
    char args[1024];
    snprintf(args, sizeof args,
             "--pattern constant:color=0.5,0.25,1.5 8x4 3 -d uint8 -o '%s' -d uint16 "
             "-o '%s' -d float -o '%s' -o '%s'",
             jpg, t16, tf, hdr);
    free(run_ok("%s", args));
    char *err = NULL;
    sp__image img = {0};

    /* 8-bit JPEG: codes 128, 64, 255 (lossy, but a flat colour is exact
     * within a code), sRGB-decoded */
    assert_int_equal(sp__image_read(jpg, SP_COLORSPACE_SRGB, &img, &err), SP_OK);
    assert_int_equal(img.width, 8);
    assert_int_equal(img.height, 4);
    assert_int_equal(img.channels, 3);
    assert_true(fabsf(img.pixels[0] - sp__srgb_to_linear(128.0f / 255.0f)) < 0.005f);
    assert_true(fabsf(img.pixels[1] - sp__srgb_to_linear(64.0f / 255.0f)) < 0.003f);
    assert_true(fabsf(img.pixels[2] - 1.0f) < 0.01f);
    sp__image_free(&img);

    /* 16-bit TIFF: 0.5 is code 32768 (OIIO rounds), 1.5 clamps to 65535 */
    assert_int_equal(sp__image_read(t16, SP_COLORSPACE_LINEAR, &img, &err), SP_OK);
    assert_true(img.pixels[0] == (float)(32768.0 / 65535.0));
    assert_true(img.pixels[1] == (float)(16384.0 / 65535.0));
    assert_true(img.pixels[2] == 1.0f);
    sp__image_free(&img);
    assert_int_equal(sp__image_read(t16, SP_COLORSPACE_SRGB, &img, &err), SP_OK);
    assert_true(img.pixels[0] == sp__srgb_to_linear((float)(32768.0 / 65535.0)));
    sp__image_free(&img);

    /* float TIFF and HDR: linear whatever is asked, above 1 kept */
    assert_int_equal(sp__image_read(tf, SP_COLORSPACE_SRGB, &img, &err), SP_OK);
    assert_true(img.pixels[0] == 0.5f && img.pixels[1] == 0.25f && img.pixels[2] == 1.5f);
    sp__image_free(&img);
    assert_int_equal(sp__image_read(hdr, SP_COLORSPACE_SRGB, &img, &err), SP_OK);
    /* RGBE: 8-bit mantissas with a shared exponent; these values are exact */
    assert_true(img.pixels[0] == 0.5f && img.pixels[1] == 0.25f && img.pixels[2] == 1.5f);
    sp__image_free(&img);
    int w = 0, h = 0, c = 0;
    assert_int_equal(sp__image_info(hdr, &w, &h, &c, &err), SP_OK);
    assert_true(w == 8 && h == 4 && c == 3);
    free(jpg);
    free(t16);
    free(tf);
    free(hdr);
    tu_rmtree(dir);
    free(dir);
}

/* --- HDRIs ---------------------------------------------------------------- */

static void test_read_hdris(void **state)
{
    (void)state;
    char *hdri = tu_src("materials_db/hdri");
    sp__strlist files = {0};
    assert_int_equal(sp__list_dir(hdri, ".exr", &files), SP_OK);
    assert_true(files.count >= 1);
    for (size_t i = 0; i < files.count; i++) {
        char *path = join(hdri, files.items[i]);
        char *err = NULL;
        int w = 0, h = 0, ch = 0;
        assert_int_equal(sp__image_info(path, &w, &h, &ch, &err), SP_OK);
        sp__image img = {0};
        sp_status st = sp__image_read(path, SP_COLORSPACE_SRGB, &img, &err);
        if (st != SP_OK)
            fprintf(stderr, "%s\n", err);
        assert_int_equal(st, SP_OK);
        assert_int_equal(img.width, w);
        assert_int_equal(img.height, h);
        assert_int_equal(img.channels, ch);
        /* equirectangular environment maps: 2:1, at least 64 x 32 */
        assert_true(img.width >= 64 && img.height >= 32);
        assert_int_equal(img.width, 2 * img.height);
        assert_true(img.channels == 3 || img.channels == 4);
        size_t n = (size_t)img.width * img.height * img.channels;
        float mx = 0.0f;
        size_t above1 = 0;
        for (size_t k = 0; k < n; k++) {
            assert_true(isfinite(img.pixels[k]));
            if (img.pixels[k] > mx)
                mx = img.pixels[k];
            above1 += img.pixels[k] > 1.0f;
        }
        assert_true(mx > 1.0f); /* high dynamic range */
        assert_true(above1 > 0);
        /* float data: taken as linear whatever is asked */
        sp__image lin = {0};
        assert_int_equal(sp__image_read(path, SP_COLORSPACE_LINEAR, &lin, &err), SP_OK);
        assert_memory_equal(lin.pixels, img.pixels, n * sizeof(float));
        sp__image_free(&lin);
        sp__image_free(&img);
        free(path);
    }
    sp__strlist_free(&files);
    free(hdri);
}

/* --- EXR ----------------------------------------------------------------- */

enum { EW = 37, EH = 70, ALB_STRIDE = EW + 3 };

typedef struct exr_data {
    float rgba[EH][EW][4];
    float depth[EH][EW];
    float normal[EH][EW][3];
    float albedo[3][EH][ALB_STRIDE]; /* planar, padded rows */
    uint32_t instance[EH][EW], klass[EH][EW], material[EH][EW];
} exr_data;

static void fill_exr_data(exr_data *d)
{
    for (int y = 0; y < EH; y++) {
        for (int x = 0; x < EW; x++) {
            int i = y * EW + x;
            d->rgba[y][x][0] = (float)i / 97.0f;
            d->rgba[y][x][1] = 1.0f / (float)(i + 3);
            d->rgba[y][x][2] = (float)(i % 13) * 1e-5f - 2.5e-5f;
            d->rgba[y][x][3] = (float)(i % 5) * 0.25f;
            /* exact in 9 decimals, as oiiotool prints them */
            d->depth[y][x] = (i % 11 == 0) ? INFINITY : (float)i * 0.125f;
            d->normal[y][x][0] = (float)(x % 9) * 0.25f - 1.0f;
            d->normal[y][x][1] = (float)(y % 5) * -0.5f;
            d->normal[y][x][2] = 0.375f;
            for (int c = 0; c < 3; c++)
                d->albedo[c][y][x] = (float)(i % 17) / 16.0f + (float)c / 3.0f;
            d->instance[y][x] = (uint32_t)i * 2654435761u;
            d->klass[y][x] = (uint32_t)(i % 7);
            d->material[y][x] = 0xffffffffu - (uint32_t)i;
        }
        for (int x = EW; x < ALB_STRIDE; x++)
            for (int c = 0; c < 3; c++)
                d->albedo[c][y][x] = NAN; /* padding: never read */
    }
    d->rgba[0][0][0] = 70000.0f;  /* beyond half: inf */
    d->rgba[0][0][1] = 65504.0f;  /* largest half */
}

/* Channels in a deliberately unsorted order. */
static size_t exr_channels(const exr_data *d, sp__exr_channel *ch)
{
    const size_t px4 = 4 * sizeof(float), row4 = EW * px4;
    const size_t px3 = 3 * sizeof(float), row3 = EW * px3;
    const size_t pa = sizeof(float), rowa = ALB_STRIDE * sizeof(float);
    const size_t pu = sizeof(uint32_t), rowu = EW * sizeof(uint32_t);
    size_t n = 0;
    ch[n++] = (sp__exr_channel){"normal.Z", SP__EXR_FLOAT, &d->normal[0][0][2], px3, row3};
    ch[n++] = (sp__exr_channel){"instance.id", SP__EXR_UINT, &d->instance[0][0], pu, rowu};
    ch[n++] = (sp__exr_channel){"R", SP__EXR_HALF, &d->rgba[0][0][0], px4, row4};
    ch[n++] = (sp__exr_channel){"G", SP__EXR_HALF, &d->rgba[0][0][1], px4, row4};
    ch[n++] = (sp__exr_channel){"B", SP__EXR_HALF, &d->rgba[0][0][2], px4, row4};
    ch[n++] = (sp__exr_channel){"A", SP__EXR_HALF, &d->rgba[0][0][3], px4, row4};
    ch[n++] = (sp__exr_channel){"depth.Z", SP__EXR_FLOAT, &d->depth[0][0], sizeof(float),
                                EW * sizeof(float)};
    ch[n++] = (sp__exr_channel){"normal.X", SP__EXR_FLOAT, &d->normal[0][0][0], px3, row3};
    ch[n++] = (sp__exr_channel){"normal.Y", SP__EXR_FLOAT, &d->normal[0][0][1], px3, row3};
    ch[n++] = (sp__exr_channel){"albedo.R", SP__EXR_HALF, &d->albedo[0][0][0], pa, rowa};
    ch[n++] = (sp__exr_channel){"albedo.G", SP__EXR_HALF, &d->albedo[1][0][0], pa, rowa};
    ch[n++] = (sp__exr_channel){"albedo.B", SP__EXR_HALF, &d->albedo[2][0][0], pa, rowa};
    ch[n++] = (sp__exr_channel){"material.id", SP__EXR_UINT, &d->material[0][0], pu, rowu};
    ch[n++] = (sp__exr_channel){"class.id", SP__EXR_UINT, &d->klass[0][0], pu, rowu};
    return n;
}

/* Parse the `oiiotool --dumpdata` lines "Pixel (x, y): v0 v1 ..." of one
 * image (w x h, nch channels) into values[(y * w + x) * nch + c] (owned). */
static double *parse_dump(const char *out, int w, int h, int nch)
{
    double *v = calloc((size_t)w * h * nch, sizeof *v);
    char *seen = calloc((size_t)w * h, 1);
    assert_non_null(v);
    assert_non_null(seen);
    const char *p = out;
    while ((p = strstr(p, "Pixel (")) != NULL) {
        int x = -1, y = -1, used = 0;
        if (sscanf(p, "Pixel (%d, %d):%n", &x, &y, &used) != 2 || used == 0)
            break;
        assert_true(x >= 0 && x < w && y >= 0 && y < h);
        if (seen[(size_t)y * w + x])
            break; /* the next image's pixels */
        seen[(size_t)y * w + x] = 1;
        p += used;
        for (int c = 0; c < nch; c++) {
            char *end;
            v[((size_t)y * w + x) * nch + c] = strtod(p, &end);
            assert_true(end != p);
            p = end;
        }
    }
    for (int i = 0; i < w * h; i++)
        assert_true(seen[i]);
    free(seen);
    return v;
}

/* The part of oiiotool's output about `path` (owned): from its first line
 * ("Reading PATH" for --info, "PATH :" for --dumpdata) to the next
 * "Reading " line or the end. */
static char *section(const char *out, const char *path, int info)
{
    char key[4200];
    snprintf(key, sizeof key, info ? "Reading %s\n" : "%s ", path);
    const char *start = strstr(out, key);
    if (!start) {
        fprintf(stderr, "no section for %s in:\n%s\n", path, out);
        fail();
        return NULL;
    }
    const char *end = strstr(start + 1, "\nReading ");
    size_t n = end ? (size_t)(end - start) : strlen(start);
    char *r = sp__strndup(start, n);
    assert_non_null(r);
    return r;
}

/* Check the EXR at path against d; info and dump: the output of
 * `oiiotool --info -v` and `oiiotool --dumpdata` over it (and others). */
static void check_exr(const char *path, const exr_data *d, const char *compression,
                      const char *info_all, const char *dump_all)
{
    char *err = NULL;
    /* the channel list, with types, in OIIO's order: RGBA first, then the
     * file's sorted order except that OIIO puts each layer's R, G, B (and
     * X, Y, Z) in that order */
    char *info = section(info_all, path, 1);
    static const char *const list =
        "channel list: R (half), G (half), B (half), A (half), albedo.R (half), "
        "albedo.G (half), albedo.B (half), class.id (uint), depth.Z (float), "
        "instance.id (uint), material.id (uint), normal.X (float), normal.Y (float), "
        "normal.Z (float)";
    if (!strstr(info, list))
        fprintf(stderr, "%s\n", info);
    assert_non_null(strstr(info, list));
    char comp[64];
    snprintf(comp, sizeof comp, "compression: \"%s\"", compression);
    if (!strstr(info, comp))
        fprintf(stderr, "%s\n", info);
    assert_non_null(strstr(info, comp));
    char dims[64];
    snprintf(dims, sizeof dims, "%d x %4d, 14 channel", EW, EH);
    assert_non_null(strstr(info, dims));
    free(info);

    /* HALF beauty through OIIO: exactly the half-rounded values */
    sp__image img = {0};
    assert_int_equal(sp__image_read(path, SP_COLORSPACE_SRGB, &img, &err), SP_OK);
    assert_int_equal(img.width, EW);
    assert_int_equal(img.height, EH);
    assert_int_equal(img.channels, 4);
    for (int y = 0; y < EH; y++)
        for (int x = 0; x < EW; x++)
            for (int c = 0; c < 4; c++) {
                float got = img.pixels[((size_t)y * EW + x) * 4 + c];
                float src = d->rgba[y][x][c];
                assert_true(same_bits(got, half_round(src)));
#if defined(__FLT16_MAX__)
                assert_true(same_bits(got, (float)(_Float16)src));
#endif
            }
    assert_true(isinf(img.pixels[0]));
    assert_true(img.pixels[1] == 65504.0f);
    sp__image_free(&img);

    /* UINT passes through OIIO: exact */
    static const char *const id_names[3] = {"instance.id", "class.id", "material.id"};
    const uint32_t *id_src[3] = {&d->instance[0][0], &d->klass[0][0], &d->material[0][0]};
    for (int k = 0; k < 3; k++) {
        uint32_t *ids = NULL;
        int w = 0, h = 0;
        assert_int_equal(sp__image_read_ids(path, id_names[k], &ids, &w, &h, &err), SP_OK);
        assert_int_equal(w, EW);
        assert_int_equal(h, EH);
        for (int i = 0; i < EW * EH; i++)
            assert_int_equal(ids[i], id_src[k][i]);
        free(ids);
    }

    /* FLOAT and HALF passes as oiiotool prints them (channel indices as in
     * the list above) */
    char *dump = section(dump_all, path, 0);
    double *v = parse_dump(dump, EW, EH, 14);
    for (int y = 0; y < EH; y++)
        for (int x = 0; x < EW; x++) {
            const double *p = v + ((size_t)y * EW + x) * 14;
            assert_true(p[8] == d->depth[y][x]);
            assert_true(p[11] == d->normal[y][x][0]);
            assert_true(p[12] == d->normal[y][x][1]);
            assert_true(p[13] == d->normal[y][x][2]);
            for (int c = 0; c < 3; c++)
                assert_true(fabs(p[4 + c] - half_round(d->albedo[c][y][x])) < 1e-9);
        }
    free(v);
    free(dump);
}

static void test_exr_write(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    exr_data *d = calloc(1, sizeof *d);
    assert_non_null(d);
    fill_exr_data(d);
    sp__exr_channel ch[16];
    size_t n = exr_channels(d, ch);
    /* none, zip, piz, and zip by default (NULL options) */
    static const char *const files[4] = {"passes_none.exr", "passes_zip.exr",
                                         "passes_piz.exr", "passes_default.exr"};
    static const char *const comps[4] = {"none", "zip", "piz", "zip"};
    char *paths[4];
    for (int k = 0; k < 4; k++) {
        paths[k] = join(dir, files[k]);
        sp__exr_options opt = SP__EXR_OPTIONS_DEFAULT;
        opt.compression = k;
        char *err = NULL;
        sp_status st = sp__exr_write(paths[k], EW, EH, ch, n, k < 3 ? &opt : NULL, &err);
        if (st != SP_OK)
            fprintf(stderr, "%s\n", err);
        assert_int_equal(st, SP_OK);
        assert_null(err);
    }
    /* one oiiotool run for all files (each run costs ~0.5 s of start-up) */
    char *info = run_ok("--info -v %s/passes_*.exr", dir);
    char *dump = run_ok("--dumpdata %s/passes_*.exr", dir);
    for (int k = 0; k < 4; k++)
        check_exr(paths[k], d, comps[k], info, dump);
    free(info);
    free(dump);

    /* deterministic bytes */
    size_t na = 0, nb = 0;
    char *ba = tu_read(paths[1], &na), *bb = tu_read(paths[3], &nb);
    assert_non_null(ba);
    assert_non_null(bb);
    assert_int_equal(na, nb);
    assert_memory_equal(ba, bb, na);
    free(ba);
    free(bb);
    int tmp = 0;
    assert_int_equal(count_entries(dir, &tmp), 4);
    assert_int_equal(tmp, 0);
    for (int k = 0; k < 4; k++)
        free(paths[k]);
    free(d);
    tu_rmtree(dir);
    free(dir);
}

static void test_exr_float_rgb_exact(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *path = join(dir, "rgb.exr");
    enum { W = 19, H = 23 };
    static float px[W * H * 3];
    uint32_t s = 12345;
    for (int i = 0; i < W * H * 3; i++) {
        /* arbitrary finite floats of every magnitude and sign */
        uint32_t bits;
        do {
            s = s * 1664525u + 1013904223u;
            bits = s;
        } while ((bits & 0x7f800000u) == 0x7f800000u);
        memcpy(&px[i], &bits, sizeof bits);
    }
    px[0] = INFINITY;
    px[1] = -0.0f;
    px[2] = 0x1p-149f;
    sp__exr_channel ch[3] = {
        {"B", SP__EXR_FLOAT, px + 2, 12, 12 * W},
        {"R", SP__EXR_FLOAT, px + 0, 12, 12 * W},
        {"G", SP__EXR_FLOAT, px + 1, 12, 12 * W},
    };
    for (int comp = 0; comp < 3; comp++) {
        sp__exr_options opt = SP__EXR_OPTIONS_DEFAULT;
        opt.compression = comp;
        char *err = NULL;
        assert_int_equal(sp__exr_write(path, W, H, ch, 3, &opt, &err), SP_OK);
        sp__image img = {0};
        assert_int_equal(sp__image_read(path, SP_COLORSPACE_SRGB, &img, &err), SP_OK);
        assert_int_equal(img.width, W);
        assert_int_equal(img.height, H);
        assert_int_equal(img.channels, 3);
        assert_memory_equal(img.pixels, px, sizeof px);
        sp__image_free(&img);
        /* overwriting an existing file works (rename replaces it) */
    }
    char *info = run_ok("--info -v '%s'", path);
    assert_non_null(strstr(info, "channel list: R, G, B"));
    assert_non_null(strstr(info, "3 channel, float openexr"));
    free(info);
    free(path);
    tu_rmtree(dir);
    free(dir);
}

/* Header attributes (sp__exr_options.attributes): what oiiotool reads back,
 * an older options struct without them, and bad ones refused. */
static void test_exr_attributes(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *path = join(dir, "attrs.exr");
    float px[4 * 3] = {0.25f, 0.5f, 1.0f, 2.0f};
    sp__exr_channel ch = {"R", SP__EXR_FLOAT, px, 4, 4 * 4};
    char value[2000];
    for (size_t i = 0; i + 1 < sizeof value; i++)
        value[i] = (char)('a' + i % 26);
    value[sizeof value - 1] = '\0';
    sp__exr_attribute a[4] = {
        {"chromaticities", SP__EXR_ATTR_CHROMATICITIES, NULL,
         {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f}},
        {"worldToCamera", SP__EXR_ATTR_M44F, NULL,
         {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}},
        {"cryptomatte/0123456/a_name_longer_than_31", SP__EXR_ATTR_STRING, "{\"x\":\"01\"}", {0}},
        {"long/value", SP__EXR_ATTR_STRING, value, {0}},
    };
    sp__exr_options opt = SP__EXR_OPTIONS_DEFAULT;
    opt.attributes = a;
    opt.attribute_count = 4;
    char *err = NULL;
    assert_int_equal(sp__exr_write(path, 4, 3, &ch, 1, &opt, &err), SP_OK);
    char *info = run_ok("--info -v %s", path);
    assert_non_null(strstr(info, "chromaticities: 0.64, 0.33, 0.3, 0.6, 0.15, 0.06, 0.3127, 0.329"));
    assert_non_null(strstr(info, "worldToCamera: 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, "
                                 "15, 16"));
    assert_non_null(strstr(info, "cryptomatte/0123456/a_name_longer_than_31: \"{\"x\":\"01\"}\""));
    char want[2100];
    snprintf(want, sizeof want, "long/value: \"%s\"", value);
    assert_non_null(strstr(info, want));
    free(info);

    /* an options struct from before the attributes: compression only */
    opt.struct_size = offsetof(sp__exr_options, attributes);
    opt.compression = SP__EXR_COMPRESSION_NONE;
    assert_int_equal(sp__exr_write(path, 4, 3, &ch, 1, &opt, &err), SP_OK);
    info = run_ok("--info -v %s", path);
    assert_non_null(strstr(info, "compression: \"none\""));
    assert_null(strstr(info, "worldToCamera"));
    free(info);

    /* refused: a required attribute's name, a duplicate, NULL string,
     * unknown type, no name, attributes missing */
    opt = (sp__exr_options)SP__EXR_OPTIONS_DEFAULT;
    sp__exr_attribute bad[2] = {a[2], a[2]};
    opt.attributes = bad;
    opt.attribute_count = 2;
    expect_error(sp__exr_write(path, 4, 3, &ch, 1, &opt, &err), SP_ERROR_INVALID_ARGUMENT, &err,
                 path, "duplicate attribute \"cryptomatte/0123456/a_name_longer_than_31\"");
    opt.attribute_count = 1;
    bad[0].name = "channels";
    expect_error(sp__exr_write(path, 4, 3, &ch, 1, &opt, &err), SP_ERROR_INVALID_ARGUMENT, &err,
                 path, "attribute \"channels\" is written by the writer itself");
    bad[0].name = "x";
    bad[0].string = NULL;
    expect_error(sp__exr_write(path, 4, 3, &ch, 1, &opt, &err), SP_ERROR_INVALID_ARGUMENT, &err,
                 path, "NULL or too long string");
    bad[0].type = (sp__exr_attr_type)7;
    expect_error(sp__exr_write(path, 4, 3, &ch, 1, &opt, &err), SP_ERROR_INVALID_ARGUMENT, &err,
                 path, "unknown type 7");
    bad[0].name = "";
    expect_error(sp__exr_write(path, 4, 3, &ch, 1, &opt, &err), SP_ERROR_INVALID_ARGUMENT, &err,
                 path, "attribute 0: the name must be 1 to 255 bytes");
    opt.attributes = NULL;
    expect_error(sp__exr_write(path, 4, 3, &ch, 1, &opt, &err), SP_ERROR_INVALID_ARGUMENT, &err,
                 path, "1 attributes but NULL attributes");
    /* the failed writes left the last good file as it was */
    int tmp = 0;
    assert_int_equal(count_entries(dir, &tmp), 1);
    assert_int_equal(tmp, 0);
    free(path);
    tu_rmtree(dir);
    free(dir);
}

static void test_exr_invalid_arguments(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *path = join(dir, "bad.exr");
    float f[4] = {0};
    uint32_t u[4] = {0};
    char *err = NULL;
    sp__exr_channel ok = {"R", SP__EXR_FLOAT, f, 4, 8};
    sp__exr_channel two[2] = {ok, ok};
    expect_error(sp__exr_write(path, 2, 2, two, 2, NULL, &err), SP_ERROR_INVALID_ARGUMENT,
                 &err, path, "duplicate channel \"R\"");
    sp__exr_channel c = ok;
    c.pixel_stride = 2;
    expect_error(sp__exr_write(path, 2, 2, &c, 1, NULL, &err), SP_ERROR_INVALID_ARGUMENT,
                 &err, path, "stride");
    c = ok;
    c.row_stride = 4; /* rows would overlap */
    expect_error(sp__exr_write(path, 2, 2, &c, 1, NULL, &err), SP_ERROR_INVALID_ARGUMENT,
                 &err, path, "stride");
    c = ok;
    c.name = "";
    expect_error(sp__exr_write(path, 2, 2, &c, 1, NULL, &err), SP_ERROR_INVALID_ARGUMENT,
                 &err, path, "name");
    char longname[300];
    memset(longname, 'x', sizeof longname - 1);
    longname[sizeof longname - 1] = '\0';
    c.name = longname;
    expect_error(sp__exr_write(path, 2, 2, &c, 1, NULL, &err), SP_ERROR_INVALID_ARGUMENT,
                 &err, path, "name");
    c = ok;
    c.data = NULL;
    expect_error(sp__exr_write(path, 2, 2, &c, 1, NULL, &err), SP_ERROR_INVALID_ARGUMENT,
                 &err, path, "NULL data");
    c = ok;
    c.type = (sp__exr_type)7;
    expect_error(sp__exr_write(path, 2, 2, &c, 1, NULL, &err), SP_ERROR_INVALID_ARGUMENT,
                 &err, path, "type");
    expect_error(sp__exr_write(path, 0, 2, &ok, 1, NULL, &err), SP_ERROR_INVALID_ARGUMENT,
                 &err, path, "size");
    expect_error(sp__exr_write(path, 2, 2, &ok, 0, NULL, &err), SP_ERROR_INVALID_ARGUMENT,
                 &err, path, "no channels");
    expect_error(sp__exr_write(path, 1 << 15, 1 << 15, &ok, 1, NULL, &err),
                 SP_ERROR_OUT_OF_RANGE, &err, path, "larger");
    sp__exr_options opt = SP__EXR_OPTIONS_DEFAULT;
    opt.compression = 9;
    expect_error(sp__exr_write(path, 2, 2, &ok, 1, &opt, &err), SP_ERROR_INVALID_ARGUMENT,
                 &err, path, "compression");
    opt = (sp__exr_options)SP__EXR_OPTIONS_DEFAULT;
    opt.struct_size = 0;
    expect_error(sp__exr_write(path, 2, 2, &ok, 1, &opt, &err), SP_ERROR_INVALID_ARGUMENT,
                 &err, path, "struct_size");
    assert_int_equal(sp__exr_write(NULL, 2, 2, &ok, 1, NULL, &err), SP_ERROR_INVALID_ARGUMENT);
    free(err);
    /* NULL error pointer is allowed */
    assert_int_equal(sp__exr_write(path, 2, 2, two, 2, NULL, NULL), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(count_entries(dir, NULL), 0);

    /* a long (> 31 bytes) but valid name and a UINT channel */
    sp__exr_channel lc[2] = {{"a.very.long.layer.name.for.some.pass.X", SP__EXR_FLOAT, f, 4, 8},
                             {"id", SP__EXR_UINT, u, 4, 8}};
    assert_int_equal(sp__exr_write(path, 2, 2, lc, 2, NULL, &err), SP_OK);
    char *info = run_ok("--info -v '%s'", path);
    assert_non_null(strstr(info, "a.very.long.layer.name.for.some.pass.X (float)"));
    free(info);
    free(path);
    tu_rmtree(dir);
    free(dir);
}

/* --- error paths ----------------------------------------------------------- */

/* Every reader on a bad file: the error, zeroed outputs, no leak.  The id
 * reader reads `id_channel`. */
static void expect_read_error_ch(const char *path, const char *id_channel, sp_status want,
                                 const char *needle)
{
    char *err = NULL;
    sp__image img = {(int)0xdead, 1, 1, (float *)&img};
    expect_error(sp__image_read(path, SP_COLORSPACE_SRGB, &img, &err), want, &err, path,
                 needle);
    assert_null(img.pixels);
    assert_int_equal(img.width, 0);
    int w = 5, h = 5, c = 5;
    sp_status st = sp__image_info(path, &w, &h, &c, &err);
    if (st != SP_OK) {
        assert_int_equal(w, 0);
        assert_int_equal(h, 0);
        assert_int_equal(c, 0);
        expect_error(st, st, &err, path, NULL);
    }
    uint32_t *ids = (uint32_t *)&w;
    expect_error(sp__image_read_ids(path, id_channel, &ids, &w, &h, &err), want, &err, path,
                 needle);
    assert_null(ids);
    /* no message asked: still no crash, no leak */
    assert_int_equal(sp__image_read(path, SP_COLORSPACE_LINEAR, &img, NULL), want);
}

static void expect_read_error(const char *path, sp_status want, const char *needle)
{
    expect_read_error_ch(path, NULL, want, needle);
}

static void test_read_errors(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *missing = join(dir, "missing.png");
    expect_read_error(missing, SP_ERROR_IO, "No such file");
    expect_read_error(dir, SP_ERROR_IO, "not a regular file");

    static const char *const fixtures[] = {
        "tests/fixtures/images/garbage.png", "tests/fixtures/images/empty.exr",
        "tests/fixtures/images/bad_magic.exr", "tests/fixtures/images/truncated_header.exr"};
    for (size_t i = 0; i < sizeof fixtures / sizeof *fixtures; i++) {
        char *p = tu_src(fixtures[i]);
        expect_read_error(p, SP_ERROR_INVALID_INPUT, "not an image file OpenImageIO can read");
        free(p);
    }
    /* a PNG header announcing 65535 x 65535: refused before allocating */
    char *huge = tu_src("tests/fixtures/images/huge.png");
    expect_read_error(huge, SP_ERROR_OUT_OF_RANGE, "larger than");
    free(huge);

    /* truncated pixel data: an EXR made here, and a bundled HDRI */
    enum { W = 64, H = 64 };
    static float px[W * H];
    for (int i = 0; i < W * H; i++)
        px[i] = (float)(i * 7919 % 1000) / 7.0f;
    sp__exr_channel ch[2] = {{"Y", SP__EXR_FLOAT, px, 4, 4 * W},
                             {"instance.id", SP__EXR_UINT, px, 4, 4 * W}};
    char *good = join(dir, "good.exr");
    char *err = NULL;
    assert_int_equal(sp__exr_write(good, W, H, ch, 2, NULL, &err), SP_OK);
    char *cut = join(dir, "truncated.exr");
    copy_truncated(good, cut, 0.5);
    expect_read_error_ch(cut, "instance.id", SP_ERROR_INVALID_INPUT, "corrupt or truncated");
    char *city = tu_src("materials_db/hdri/city.exr");
    char *cut2 = join(dir, "city_truncated.exr");
    copy_truncated(city, cut2, 0.6);
    {
        sp__image img = {0};
        expect_error(sp__image_read(cut2, SP_COLORSPACE_LINEAR, &img, &err),
                     SP_ERROR_INVALID_INPUT, &err, cut2, "corrupt or truncated");
    }
    /* a truncated PNG */
    char *png = join(dir, "good.png");
    assert_int_equal(sp__png_write(png, px, W, H, 1, 16, 0, &err), SP_OK);
    char *cutpng = join(dir, "truncated.png");
    copy_truncated(png, cutpng, 0.5);
    expect_read_error(cutpng, SP_ERROR_INVALID_INPUT, "corrupt or truncated");

    /* ids: missing channel, float channel */
    uint32_t *ids = NULL;
    int w = 0, h = 0;
    expect_error(sp__image_read_ids(good, "class.id", &ids, &w, &h, &err), SP_ERROR_NOT_FOUND,
                 &err, good, "the channels are: Y, instance.id");
    expect_error(sp__image_read_ids(good, "Y", &ids, &w, &h, &err), SP_ERROR_INVALID_INPUT,
                 &err, good, "not unsigned integer ids");
    assert_null(ids);
    assert_int_equal(sp__image_read(NULL, SP_COLORSPACE_SRGB, NULL, &err),
                     SP_ERROR_INVALID_ARGUMENT);
    free(err);

    free(png);
    free(cutpng);
    free(city);
    free(cut2);
    free(cut);
    free(good);
    free(missing);
    tu_rmtree(dir);
    free(dir);
}

/* Copies of a good file with a few bytes changed at pseudo-random places:
 * every reader must give SP_OK or an error naming the file (never a crash
 * or a sanitizer report). */
static void corrupt_and_read(const char *good, const char *bad, int rounds)
{
    size_t len = 0;
    unsigned char *orig = (unsigned char *)tu_read(good, &len);
    assert_non_null(orig);
    assert_true(len > 64);
    uint32_t s = 2463534242u;
    int ok_count = 0;
    for (int r = 0; r < rounds; r++) {
        unsigned char *c = malloc(len);
        assert_non_null(c);
        memcpy(c, orig, len);
        /* odd rounds anywhere (mostly the header), even rounds past the
         * first quarter (offset tables and pixel data: the decoders) */
        size_t from = r % 2 ? 0 : len / 4;
        for (int k = 0; k < 3; k++) {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            c[from + s % (len - from)] ^= (unsigned char)(1u + (s >> 24) % 255u);
        }
        FILE *f = fopen(bad, "wb");
        assert_non_null(f);
        assert_int_equal(fwrite(c, 1, len, f), len);
        assert_int_equal(fclose(f), 0);
        free(c);
        char *err = NULL;
        sp__image img = {0};
        sp_status st = sp__image_read(bad, SP_COLORSPACE_SRGB, &img, &err);
        ok_count += st == SP_OK;
        if (st == SP_OK) {
            assert_non_null(img.pixels);
            sp__image_free(&img);
        } else {
            assert_true(st == SP_ERROR_INVALID_INPUT || st == SP_ERROR_OUT_OF_RANGE);
            expect_error(st, st, &err, bad, NULL);
        }
        uint32_t *ids = NULL;
        int w = 0, h = 0;
        st = sp__image_read_ids(bad, "instance.id", &ids, &w, &h, &err);
        if (st == SP_OK)
            free(ids);
        else
            expect_error(st, st, &err, bad, NULL);
    }
    if (getenv("SP_TEST_VERBOSE"))
        fprintf(stderr, "%s: %d of %d corrupted copies still read\n", good, ok_count, rounds);
    free(orig);
}

static void test_corrupt_files(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    enum { W = 64, H = 48 };
    static float px[W * H * 3];
    static uint32_t ids[W * H];
    for (int i = 0; i < W * H * 3; i++)
        px[i] = (float)(i % 251) / 50.0f;
    for (int i = 0; i < W * H; i++)
        ids[i] = (uint32_t)(i / 100);
    sp__exr_channel ch[4] = {{"R", SP__EXR_HALF, px, 12, 12 * W},
                             {"G", SP__EXR_HALF, px + 1, 12, 12 * W},
                             {"B", SP__EXR_FLOAT, px + 2, 12, 12 * W},
                             {"instance.id", SP__EXR_UINT, ids, 4, 4 * W}};
    char *err = NULL;
    static const char *const names[3] = {"none", "zip", "piz"};
    for (int comp = 0; comp < 3; comp++) {
        char file[32];
        snprintf(file, sizeof file, "good_%s.exr", names[comp]);
        char *good = join(dir, file);
        sp__exr_options opt = SP__EXR_OPTIONS_DEFAULT;
        opt.compression = comp;
        assert_int_equal(sp__exr_write(good, W, H, ch, 4, &opt, &err), SP_OK);
        char *bad = join(dir, "bad.exr");
        corrupt_and_read(good, bad, 16);
        free(bad);
        free(good);
    }
    char *png = join(dir, "good.png");
    assert_int_equal(sp__png_write(png, px, W, H, 3, 8, 1, &err), SP_OK);
    char *badpng = join(dir, "bad.png");
    corrupt_and_read(png, badpng, 16);
    char *studio = tu_src("materials_db/hdri/studio.exr"); /* DWAB */
    char *badhdr = join(dir, "bad_studio.exr");
    corrupt_and_read(studio, badhdr, 3);
    free(badhdr);
    free(studio);
    free(badpng);
    free(png);
    tu_rmtree(dir);
    free(dir);
}

static void test_write_errors(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    float px[12] = {0};
    uint16_t ids[4] = {1, 2, 3, 4};
    sp__exr_channel ch = {"R", SP__EXR_FLOAT, px, 4, 8};
    char *err = NULL;

    /* a directory that does not exist */
    char *nodir = join(dir, "no/such/dir");
    char *p1 = join(nodir, "out.png");
    char *p2 = join(nodir, "out.exr");
    expect_error(sp__png_write(p1, px, 2, 2, 3, 8, 1, &err), SP_ERROR_IO, &err, p1,
                 "No such file");
    expect_error(sp__png_write_u16(p1, ids, 2, 2, &err), SP_ERROR_IO, &err, p1,
                 "No such file");
    expect_error(sp__exr_write(p2, 2, 2, &ch, 1, NULL, &err), SP_ERROR_IO, &err, p2,
                 "cannot write");

    /* the target is a directory: everything is written, the rename fails;
     * neither a file nor a temporary file may remain */
    char *d1 = join(dir, "taken.png");
    char *d2 = join(dir, "taken.exr");
    assert_int_equal(sp__mkdirs(d1), SP_OK);
    assert_int_equal(sp__mkdirs(d2), SP_OK);
    char *inner = join(d1, "keep");
    assert_int_equal(tu_write(inner, "x"), 0);
    expect_error(sp__png_write(d1, px, 2, 2, 3, 8, 1, &err), SP_ERROR_IO, &err, d1, "rename");
    expect_error(sp__png_write_u16(d1, ids, 2, 2, &err), SP_ERROR_IO, &err, d1, "rename");
    expect_error(sp__exr_write(d2, 2, 2, &ch, 1, NULL, &err), SP_ERROR_IO, &err, d2, "rename");
    int tmp = 0;
    assert_int_equal(count_entries(dir, &tmp), 2);
    assert_int_equal(tmp, 0);
    assert_true(file_exists(inner));

    /* invalid arguments write nothing */
    char *p3 = join(dir, "bad.png");
    expect_error(sp__png_write(p3, px, 2, 2, 5, 8, 1, &err), SP_ERROR_INVALID_ARGUMENT, &err,
                 p3, "channels");
    expect_error(sp__png_write(p3, px, 2, 2, 3, 12, 1, &err), SP_ERROR_INVALID_ARGUMENT, &err,
                 p3, "bits");
    expect_error(sp__png_write(p3, px, 0, 2, 3, 8, 1, &err), SP_ERROR_INVALID_ARGUMENT, &err,
                 p3, "size");
    expect_error(sp__png_write(p3, NULL, 2, 2, 3, 8, 1, &err), SP_ERROR_INVALID_ARGUMENT,
                 &err, p3, "NULL");
    expect_error(sp__png_write_u16(p3, ids, 1 << 15, 1 << 15, &err), SP_ERROR_OUT_OF_RANGE,
                 &err, p3, "larger");
    assert_int_equal(sp__png_write(p3, px, 2, 2, 3, 8, 1, NULL), SP_OK);
    assert_int_equal(count_entries(dir, &tmp), 3);
    assert_int_equal(tmp, 0);

    free(p3);
    free(inner);
    free(d1);
    free(d2);
    free(p1);
    free(p2);
    free(nodir);
    tu_rmtree(dir);
    free(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_srgb_curve),
        cmocka_unit_test(test_half),
        cmocka_unit_test(test_png8_srgb_round_trip),
        cmocka_unit_test(test_png_alpha_and_channels),
        cmocka_unit_test(test_png16),
        cmocka_unit_test(test_png_u16_ids),
        cmocka_unit_test(test_other_formats),
        cmocka_unit_test(test_read_hdris),
        cmocka_unit_test(test_exr_write),
        cmocka_unit_test(test_exr_float_rgb_exact),
        cmocka_unit_test(test_exr_attributes),
        cmocka_unit_test(test_exr_invalid_arguments),
        cmocka_unit_test(test_read_errors),
        cmocka_unit_test(test_corrupt_files),
        cmocka_unit_test(test_write_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
