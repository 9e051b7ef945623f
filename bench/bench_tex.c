/*
 * bench_tex - the cost of the procedural texture nodes (render/shader/tex_procedural.h,
 * docs/shader-nodes.md).  Prints figures; never a test.
 *
 * Each node, in a typical configuration (and the variants that cost differently: Noise with
 * and without its Color output, every Voronoi dimension, Smooth F1's 5^n cells, ...), is
 * evaluated at 2^18 points scattered over [-10, 10)^4 on one thread; printed: ns per
 * evaluation, the best of 3 runs of this thread's CPU time (less disturbed by other
 * processes on a shared machine than wall time).
 *
 * Usage: bench_tex [--quick]   (--quick: 2^15 points)
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "render/shader/hash.h"
#include "render/shader/tex_procedural.h"

static double thread_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef float (*eval_fn)(const float p[4]);

static const float C1[3] = {0.8f, 0.2f, 0.1f}, C2[3] = {0.1f, 0.6f, 0.3f}, MORTAR[3] = {0, 0, 1};

static float noise3(const float p[4])
{
    float f;
    sp__svm_tex_noise(3, p, p[3], 5.0f, 2.0f, 0.5f, 0.0f, &f, NULL);
    return f;
}
static float noise3_color(const float p[4])
{
    float f, c[3];
    sp__svm_tex_noise(3, p, p[3], 5.0f, 2.0f, 0.5f, 0.0f, &f, c);
    return f + c[1] + c[2];
}
static float noise3_d6_dist(const float p[4])
{
    float f;
    sp__svm_tex_noise(3, p, p[3], 5.0f, 6.0f, 0.5f, 1.0f, &f, NULL);
    return f;
}
static float noise1(const float p[4])
{
    float f;
    sp__svm_tex_noise(1, p, p[3], 5.0f, 2.0f, 0.5f, 0.0f, &f, NULL);
    return f;
}
static float noise2(const float p[4])
{
    float f;
    sp__svm_tex_noise(2, p, p[3], 5.0f, 2.0f, 0.5f, 0.0f, &f, NULL);
    return f;
}
static float noise4(const float p[4])
{
    float f;
    sp__svm_tex_noise(4, p, p[3], 5.0f, 2.0f, 0.5f, 0.0f, &f, NULL);
    return f;
}
#define VORONOI(name, dims, feat, metric)                                                     \
    static float name(const float p[4])                                                       \
    {                                                                                         \
        float d, c[3];                                                                        \
        sp__svm_tex_voronoi(dims, feat, metric, p, p[3], 5.0f, 1.0f, 1.5f, 1.0f, &d, c, NULL,  \
                            NULL, NULL);                                                      \
        return d + c[0];                                                                      \
    }
VORONOI(voronoi1_f1, 1, SP__SVM_VORONOI_F1, SP__SVM_VORONOI_EUCLIDEAN)
VORONOI(voronoi2_f1, 2, SP__SVM_VORONOI_F1, SP__SVM_VORONOI_EUCLIDEAN)
VORONOI(voronoi3_f1, 3, SP__SVM_VORONOI_F1, SP__SVM_VORONOI_EUCLIDEAN)
VORONOI(voronoi4_f1, 4, SP__SVM_VORONOI_F1, SP__SVM_VORONOI_EUCLIDEAN)
VORONOI(voronoi3_f2, 3, SP__SVM_VORONOI_F2, SP__SVM_VORONOI_EUCLIDEAN)
VORONOI(voronoi3_minkowski, 3, SP__SVM_VORONOI_F1, SP__SVM_VORONOI_MINKOWSKI)
VORONOI(voronoi3_smooth, 3, SP__SVM_VORONOI_SMOOTH_F1, SP__SVM_VORONOI_EUCLIDEAN)
VORONOI(voronoi3_edge, 3, SP__SVM_VORONOI_DISTANCE_TO_EDGE, SP__SVM_VORONOI_EUCLIDEAN)
VORONOI(voronoi3_radius, 3, SP__SVM_VORONOI_N_SPHERE_RADIUS, SP__SVM_VORONOI_EUCLIDEAN)

static float musgrave_fbm(const float p[4])
{
    return sp__svm_tex_musgrave(3, SP__SVM_MUSGRAVE_FBM, p, p[3], 5.0f, 2.0f, 2.0f, 2.0f, 0.0f,
                                1.0f);
}
static float musgrave_ridged(const float p[4])
{
    return sp__svm_tex_musgrave(3, SP__SVM_MUSGRAVE_RIDGED_MULTIFRACTAL, p, p[3], 5.0f, 8.0f,
                                2.0f, 2.0f, 1.0f, 2.0f);
}
static float wave(const float p[4])
{
    float f;
    sp__svm_tex_wave(SP__SVM_WAVE_BANDS, SP__SVM_WAVE_BANDS_X, 0, SP__SVM_WAVE_SIN, p, 5.0f,
                     0.0f, 2.0f, 1.0f, 0.5f, 0.0f, NULL, &f);
    return f;
}
static float wave_distorted(const float p[4])
{
    float f;
    sp__svm_tex_wave(SP__SVM_WAVE_RINGS, 0, SP__SVM_WAVE_RINGS_SPHERICAL, SP__SVM_WAVE_SIN, p,
                     5.0f, 4.0f, 2.0f, 1.0f, 0.5f, 0.0f, NULL, &f);
    return f;
}
static float magic(const float p[4])
{
    float f, c[3];
    sp__svm_tex_magic(2, p, 5.0f, 1.0f, c, &f);
    return f;
}
static float brick(const float p[4])
{
    float f, c[3];
    sp__svm_tex_brick(0.5f, 2, 1.0f, 2, p, C1, C2, MORTAR, 5.0f, 0.02f, 0.1f, 0.0f, 0.5f, 0.25f,
                      c, &f);
    return f + c[0];
}
static float checker(const float p[4])
{
    float f, c[3];
    sp__svm_tex_checker(p, C1, C2, 5.0f, c, &f);
    return f + c[0];
}
static float gradient(const float p[4])
{
    float f;
    sp__svm_tex_gradient(SP__SVM_GRADIENT_SPHERICAL, p, NULL, &f);
    return f;
}
static float white_noise(const float p[4])
{
    float f, c[3];
    sp__svm_tex_white_noise(3, p, p[3], &f, c);
    return f + c[0];
}

static const struct {
    const char *name;
    eval_fn fn;
} benches[] = {
    {"Noise 1D, detail 2", noise1},
    {"Noise 2D, detail 2", noise2},
    {"Noise 3D, detail 2 (Fac)", noise3},
    {"Noise 3D, detail 2 (Fac + Color)", noise3_color},
    {"Noise 3D, detail 6, distortion 1", noise3_d6_dist},
    {"Noise 4D, detail 2", noise4},
    {"Voronoi 1D F1", voronoi1_f1},
    {"Voronoi 2D F1", voronoi2_f1},
    {"Voronoi 3D F1 (Distance + Color)", voronoi3_f1},
    {"Voronoi 4D F1", voronoi4_f1},
    {"Voronoi 3D F2", voronoi3_f2},
    {"Voronoi 3D F1 Minkowski", voronoi3_minkowski},
    {"Voronoi 3D Smooth F1", voronoi3_smooth},
    {"Voronoi 3D Distance to Edge", voronoi3_edge},
    {"Voronoi 3D N-Sphere Radius", voronoi3_radius},
    {"Musgrave 3D fBM, detail 2", musgrave_fbm},
    {"Musgrave 3D Ridged, detail 8", musgrave_ridged},
    {"Wave bands, sine", wave},
    {"Wave rings, distortion 4, detail 2", wave_distorted},
    {"Magic, depth 2", magic},
    {"Brick", brick},
    {"Checker", checker},
    {"Gradient (spherical)", gradient},
    {"White Noise 3D (Value + Color)", white_noise},
};

int main(int argc, char **argv)
{
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    size_t n = quick ? (1u << 15) : (1u << 18);
    float (*pts)[4] = malloc(n * sizeof *pts);
    if (!pts)
        return 1;
    for (size_t i = 0; i < n; i++)
        for (uint32_t k = 0; k < 4; k++)
            pts[i][k] = (sp__hash_uint2_to_float((uint32_t)i, k) * 2.0f - 1.0f) * 10.0f;

    printf("bench_tex: %zu points over [-10, 10)^4, one thread, best of 3 (thread CPU time)\n", n);
    printf("%-40s %12s\n", "node", "ns/eval");
    volatile float sink = 0.0f;
    for (size_t b = 0; b < sizeof benches / sizeof benches[0]; b++) {
        double best = 1e30;
        for (int rep = 0; rep < 3; rep++) {
            float acc = 0.0f;
            double t0 = thread_cpu();
            for (size_t i = 0; i < n; i++)
                acc += benches[b].fn(pts[i]);
            double t = thread_cpu() - t0;
            sink += acc;
            if (t < best)
                best = t;
        }
        printf("%-40s %12.1f\n", benches[b].name, 1e9 * best / (double)n);
    }
    free(pts);
    return sink == 12345.0f ? 1 : 0;
}
