/*
 * post_tool.c - the lens models of the image processing stage on the
 * command line, for tests/test_post_opencv.py (the OpenCV oracle).
 *
 *   post_tool distort MODEL fx fy cx cy skew C...   stdin "u v" lines -> "ud vd"
 *   post_tool map W H MODEL fx fy cx cy skew C...   stdout: 2 W H float32, the source
 *                                                   position of every output pixel
 *   post_tool warp W H CH MODEL fx fy cx cy skew C...  stdin W H CH float32 (the
 *                                                   pinhole image) -> stdout the
 *                                                   distorted image (bilinear)
 *
 *   post_tool margins W H MODEL fx fy cx cy skew C...   stdout "left top right bottom":
 *                                                   the overscan the lens needs
 *   post_tool warpos W H CH FILTER MODEL fx fy cx cy skew C...  stdin the
 *                                                   overscanned pinhole image, (W + left
 *                                                   + right) x (H + top + bottom) x CH
 *                                                   float32 -> stdout the W x H distorted
 *                                                   image (FILTER bilinear or nearest;
 *                                                   -1 where no source)
 *
 *   post_tool chart OUT W H ISO READ SIGMA QUALITY SEED
 *                                                   a test chart (flat patches of
 *                                                   24 levels, slanted edges) through
 *                                                   the stage: blur SIGMA (0: none),
 *                                                   noise ISO READ (ISO 0: none), the
 *                                                   sRGB tone curve; written as PNG,
 *                                                   or JPEG at QUALITY (> 0), for
 *                                                   tests/test_post_fit.py
 *
 * MODEL brown: C = k1 k2 p1 p2 [k3 [k4 k5 k6]] (OpenCV's order);
 * MODEL fisheye: C = k1 k2 k3 k4.  K in synthpipe's pixel convention
 * (pixel centres at i + 0.5).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <math.h>

#include "io/image_io.h"
#include "post/lens.h"
#include "post/post.h"

/* The chart's linear value at (x, y) (continuous pixel coordinates) of a
 * W x H chart: the top 60 % flat patches in 8 columns x 3 rows, levels
 * uniform in display value; below, a bright half-plane on a dark one whose
 * edges are tilted 5 degrees from vertical (left half) and from horizontal
 * (right half). */
static float chart_value(double x, double y, int w, int h)
{
    int top = (int)(0.6 * h) / 24 * 24;
    if (y < top) {
        int col = (int)(x * 8 / w), row = (int)(y * 3 / top);
        double v = 0.04 + 0.92 * (row * 8 + col) / 23.0;   /* display value */
        return (float)(v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4));
    }
    const double t = tan(5.0 * 3.14159265358979 / 180.0), dark = 0.03, bright = 0.5;
    double yc = 0.5 * (top + h);
    if (x < 0.5 * w) {
        double xe = 0.25 * w + t * (y - yc);
        return (float)(x > xe ? bright : dark);
    }
    double ye = yc + t * (x - 0.75 * w);
    return (float)(y > ye ? bright : dark);
}

static int chart(int argc, char **argv)
{
    if (argc != 10)
        return 2;
    const char *out = argv[2];
    int w = atoi(argv[3]), h = atoi(argv[4]);
    double iso = atof(argv[5]), read = atof(argv[6]), sigma = atof(argv[7]);
    int quality = atoi(argv[8]);
    double seed = atof(argv[9]);
    size_t n = (size_t)w * h;
    float *rgba = malloc(4 * n * sizeof *rgba), *rgb = malloc(3 * n * sizeof *rgb);
    if (!rgba || !rgb)
        return 1;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            /* the pixel's box: 16 x 16 samples, as a render's box filter */
            double sum = 0;
            for (int j = 0; j < 16; j++)
                for (int i = 0; i < 16; i++)
                    sum += chart_value(x + (i + 0.5) / 16, y + (j + 0.5) / 16, w, h);
            float v = (float)(sum / 256);
            float *p = &rgba[4 * ((size_t)y * w + x)];
            p[0] = p[1] = p[2] = v;
            p[3] = 1;
        }
    sp__post_params pp;
    sp__post_params_default(&pp);
    if (sigma > 0) {
        double f[1] = {sigma};
        sp__post_params_set(&pp, SP__POST_BLUR, 0, f);
    }
    if (iso > 0) {
        double f[4] = {iso, 10000, read, seed};
        sp__post_params_set(&pp, SP__POST_NOISE, 0, f);
    }
    double g[1] = {2.2};
    sp__post_params_set(&pp, SP__POST_TONE, 0, g); /* srgb */
    sp__post_layers l = {(uint32_t)w, (uint32_t)h, rgba, NULL, NULL, NULL, {NULL, NULL, NULL},
                         {w, w, 0.5 * w, 0.5 * h, 0}, 0};
    if (sp__post_apply(&pp, &l) != SP_OK)
        return 1;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++)
            rgb[3 * i + c] = rgba[4 * i + c];
    char *err = NULL;
    sp_status st = quality > 0 ? sp__jpeg_write(out, rgb, w, h, 0, quality, &err)
                               : sp__png_write(out, rgb, w, h, 3, 8, 0, &err);
    if (st != SP_OK) {
        fprintf(stderr, "%s\n", err ? err : "cannot write");
        return 1;
    }
    free(err);
    free(rgba);
    free(rgb);
    return 0;
}

static int parse_lens(int argc, char **argv, int at, sp__lens *lens, sp__pinhole *k)
{
    if (argc < at + 6)
        return -1;
    memset(lens, 0, sizeof *lens);
    if (!strcmp(argv[at], "brown"))
        lens->model = SP__LENS_BROWN;
    else if (!strcmp(argv[at], "fisheye"))
        lens->model = SP__LENS_FISHEYE;
    else
        return -1;
    k->fx = atof(argv[at + 1]);
    k->fy = atof(argv[at + 2]);
    k->cx = atof(argv[at + 3]);
    k->cy = atof(argv[at + 4]);
    k->skew = atof(argv[at + 5]);
    int n = argc - (at + 6);
    double c[8] = {0};
    for (int i = 0; i < n && i < 8; i++)
        c[i] = atof(argv[at + 6 + i]);
    if (lens->model == SP__LENS_BROWN) {
        lens->k[0] = c[0];
        lens->k[1] = c[1];
        lens->p[0] = c[2];
        lens->p[1] = c[3];
        lens->k[2] = c[4];
        lens->k[3] = c[5];
        lens->k[4] = c[6];
        lens->k[5] = c[7];
    } else {
        for (int i = 0; i < 4; i++)
            lens->k[i] = c[i];
    }
    return 0;
}

int main(int argc, char **argv)
{
    sp__lens lens;
    sp__pinhole k;
    if (argc >= 2 && !strcmp(argv[1], "distort") && parse_lens(argc, argv, 2, &lens, &k) == 0) {
        double u, v;
        while (scanf("%lf %lf", &u, &v) == 2) {
            double ud, vd;
            sp__lens_distort_pixel(&lens, &k, u, v, &ud, &vd);
            printf("%.17g %.17g\n", ud, vd);
        }
        return 0;
    }
    if (argc >= 4 && !strcmp(argv[1], "map") && parse_lens(argc, argv, 4, &lens, &k) == 0) {
        uint32_t w = (uint32_t)atoi(argv[2]), h = (uint32_t)atoi(argv[3]);
        float *map = malloc((size_t)w * h * 2 * sizeof *map);
        if (!map)
            return 1;
        sp__lens_map(&lens, &k, 1.0, w, h, map);
        fwrite(map, sizeof *map, (size_t)w * h * 2, stdout);
        free(map);
        return 0;
    }
    if (argc >= 5 && !strcmp(argv[1], "warp") && parse_lens(argc, argv, 5, &lens, &k) == 0) {
        uint32_t w = (uint32_t)atoi(argv[2]), h = (uint32_t)atoi(argv[3]);
        uint32_t ch = (uint32_t)atoi(argv[4]);
        size_t n = (size_t)w * h * ch;
        float *src = malloc(n * sizeof *src), *out = malloc(n * sizeof *out);
        float *map = malloc((size_t)w * h * 2 * sizeof *map);
        if (!src || !out || !map || fread(src, sizeof *src, n, stdin) != n)
            return 1;
        sp__lens_map(&lens, &k, 1.0, w, h, map);
        sp__warp(src, out, w, h, ch, 0, 0, map, SP__WARP_BILINEAR, 0.0f);
        fwrite(out, sizeof *out, n, stdout);
        free(src);
        free(out);
        free(map);
        return 0;
    }
    if (argc >= 4 && !strcmp(argv[1], "margins") && parse_lens(argc, argv, 4, &lens, &k) == 0) {
        uint32_t w = (uint32_t)atoi(argv[2]), h = (uint32_t)atoi(argv[3]), m[4];
        sp__post_params pp;
        sp__post_params_default(&pp);
        pp.enabled = 1u << SP__POST_DISTORTION;
        pp.lens = lens;
        sp__post_overscan(&pp, &k, w, h, m);
        printf("%u %u %u %u\n", m[0], m[1], m[2], m[3]);
        return 0;
    }
    if (argc >= 6 && !strcmp(argv[1], "warpos") && parse_lens(argc, argv, 6, &lens, &k) == 0) {
        /* the overscanned render (W + l + r) x (H + t + b) -> the W x H image */
        uint32_t w = (uint32_t)atoi(argv[2]), h = (uint32_t)atoi(argv[3]), m[4];
        uint32_t ch = (uint32_t)atoi(argv[4]);
        sp__warp_filter filter = !strcmp(argv[5], "nearest") ? SP__WARP_NEAREST
                                                              : SP__WARP_BILINEAR;
        sp__post_params pp;
        sp__post_params_default(&pp);
        pp.enabled = 1u << SP__POST_DISTORTION;
        pp.lens = lens;
        sp__post_overscan(&pp, &k, w, h, m);
        uint32_t fw = w + m[0] + m[2], fh = h + m[1] + m[3];
        size_t nf = (size_t)fw * fh * ch, n = (size_t)w * h * ch;
        float *src = malloc(nf * sizeof *src), *out = malloc(n * sizeof *out);
        float *map = malloc((size_t)w * h * 2 * sizeof *map);
        if (!src || !out || !map || fread(src, sizeof *src, nf, stdin) != nf)
            return 1;
        sp__lens_map(&lens, &k, 1.0, w, h, map);
        sp__warp_region(src, fw, fh, -(int32_t)m[0], -(int32_t)m[1], out, w, h, ch, 0, 0, map,
                        filter, -1.0f);
        fwrite(out, sizeof *out, n, stdout);
        free(src);
        free(out);
        free(map);
        return 0;
    }
    if (argc >= 2 && !strcmp(argv[1], "chart"))
        return chart(argc, argv);
    fprintf(stderr, "usage: post_tool distort|map|warp|margins|warpos|chart ... (see the source)\n");
    return 2;
}
