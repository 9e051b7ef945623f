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
 * MODEL brown: C = k1 k2 p1 p2 [k3 [k4 k5 k6]] (OpenCV's order);
 * MODEL fisheye: C = k1 k2 k3 k4.  K in synthpipe's pixel convention
 * (pixel centres at i + 0.5).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "post/lens.h"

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
    fprintf(stderr, "usage: post_tool distort|map|warp ... (see the source)\n");
    return 2;
}
