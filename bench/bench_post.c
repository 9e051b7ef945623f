/*
 * bench_post - the cost of the image processing stage (post/post.h,
 * docs/post.md).  Prints figures; never a test.
 *
 * A 1920 x 1080 frame (beauty RGBA, depth, normal, albedo, three id passes:
 * what sp__frame_post processes) with a smooth random picture and depths
 * from 1 to 20 m goes through each effect alone, with its defaults (the
 * geometric ones with a KITTI-like distortion and a 0.6 % chromatic
 * aberration, defocus radius 4 px), on one thread.  Printed: CPU
 * milliseconds per megapixel (best of 3 runs) and the whole stage with
 * every effect on.  The copies of the passes that sp__frame_post makes are
 * included in neither.
 *
 * Usage: bench_post [--quick]   (--quick: 640 x 480)
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "post/post.h"

static double cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

typedef struct frame {
    uint32_t w, h;
    float *rgba, *depth, *normal, *albedo, *ids[3];
} frame;

static void fill(frame *f)
{
    for (uint32_t y = 0; y < f->h; y++)
        for (uint32_t x = 0; x < f->w; x++) {
            size_t p = (size_t)y * f->w + x;
            for (int c = 0; c < 3; c++)
                f->rgba[4 * p + c] = 0.5f + 0.4f * sinf(x / (11.0f + 3 * c)) * cosf(y / 13.0f);
            f->rgba[4 * p + 3] = 1;
            f->depth[p] = 1.0f + 19.0f * (float)x / f->w;
            for (int c = 0; c < 3; c++) {
                f->normal[3 * p + c] = c == 2 ? 1.0f : 0.0f;
                f->albedo[3 * p + c] = 0.5f;
            }
            for (int k = 0; k < 3; k++)
                f->ids[k][p] = (float)((x / 97 + y / 61) % 5);
        }
}

static double run(frame *f, const sp__post_params *pp)
{
    double best = INFINITY;
    for (int rep = 0; rep < 3; rep++) {
        fill(f);
        sp__post_layers l = {f->w, f->h, f->rgba, f->depth, f->normal, f->albedo,
                             {f->ids[0], f->ids[1], f->ids[2]},
                             {0.6 * f->w, 0.6 * f->w, 0.5 * f->w, 0.5 * f->h, 0}, 0};
        double t0 = cpu();
        if (sp__post_apply(pp, &l) != SP_OK) {
            fprintf(stderr, "bench_post: sp__post_apply failed\n");
            exit(1);
        }
        double t = cpu() - t0;
        if (t < best)
            best = t;
    }
    return best;
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    frame f;
    f.w = quick ? 640 : 1920;
    f.h = quick ? 480 : 1080;
    size_t n = (size_t)f.w * f.h;
    f.rgba = malloc(4 * n * sizeof(float));
    f.depth = malloc(n * sizeof(float));
    f.normal = malloc(3 * n * sizeof(float));
    f.albedo = malloc(3 * n * sizeof(float));
    for (int k = 0; k < 3; k++)
        f.ids[k] = malloc(n * sizeof(float));
    if (!f.rgba || !f.depth || !f.normal || !f.albedo || !f.ids[0] || !f.ids[1] || !f.ids[2])
        return 1;
    double mp = n / 1e6;
    printf("bench_post: %u x %u (%.2f MP), one thread, CPU ms per megapixel (best of 3)\n", f.w,
           f.h, mp);
    sp__post_params all;
    sp__post_params_default(&all);
    for (int k = 0; k < SP__POST_KIND_COUNT; k++) {
        if (k == SP__POST_JPEG)
            continue;   /* applied by the writer, not the stage */
        sp__post_params pp;
        sp__post_params_default(&pp);
        pp.enabled = 1u << k;
        pp.lens.k[0] = -0.37;
        pp.lens.k[1] = 0.2;
        pp.lens.p[0] = 0.0014;
        pp.ca_scale[0] = 1.006;
        pp.ca_scale[1] = 0.994;
        pp.defocus_radius = 4;
        double t = run(&f, &pp);
        printf("  %-22s %8.1f ms/MP\n", sp__post_kind_name((sp__post_kind)k), 1e3 * t / mp);
    }
    sp__post_params_default(&all);
    all.enabled = ((1u << SP__POST_KIND_COUNT) - 1) & ~(1u << SP__POST_JPEG);
    all.lens.k[0] = -0.37;
    all.lens.k[1] = 0.2;
    all.ca_scale[0] = 1.006;
    all.ca_scale[1] = 0.994;
    all.defocus_radius = 4;
    double t = run(&f, &all);
    printf("  %-22s %8.1f ms/MP\n", "all of them", 1e3 * t / mp);
    free(f.rgba);
    free(f.depth);
    free(f.normal);
    free(f.albedo);
    for (int k = 0; k < 3; k++)
        free(f.ids[k]);
    return 0;
}
