/*
 * bench_effects - the cost of the procedural surface effects (effects.h,
 * docs/effects.md).  Prints figures; never a test.
 *
 * Part 1, per shading point: 2^20 surface points (random positions in a
 * unit box, random unit normals, identity transforms) are shaded with each
 * effect at amount 0.5 (defaults otherwise; icing and scratches with their
 * normal tilt) through sp__effect_apply, on one thread.  Printed: ns per
 * evaluation and, for scale, the cost of the plain material at the same
 * points: copying the parameters and building the BSDF (sp__bsdf_init) plus
 * one sp__bsdf_eval, which is what every hit costs without effects.
 *
 * Part 2, per image: one scene description (the 1 m built-in cube with
 * white plastic, in the studio environment of the bundled materials_db,
 * the camera of the gallery) rendered at 320x320 and 32 spp with all
 * threads, without effects and with each effect (amount 0.5), and with all
 * four.  Printed: wall and CPU seconds per image (best of 2 each) and their
 * ratios to plain.
 *
 * Usage: bench_effects [--quick]   (--quick: 2^17 points, 160x160 images)
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "render/bsdf.h"
#include "render/effects.h"
#include "render/noise.h"
#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "render/vecmath.h"

static double clock_s(clockid_t c)
{
    struct timespec ts;
    clock_gettime(c, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}
static double now(void) { return clock_s(CLOCK_MONOTONIC); }
/* per shading point: this thread's CPU time (less disturbed by other
 * processes on a shared machine than wall time) */
static double thread_cpu(void) { return clock_s(CLOCK_THREAD_CPUTIME_ID); }
static double process_cpu(void) { return clock_s(CLOCK_PROCESS_CPUTIME_ID); }

static const sp__xform identity = {{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}};

static void make_hits(sp__effect_hit *h, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        float u[5];
        for (int k = 0; k < 5; k++)
            u[k] = sp__noise_hash3_unit((int32_t)i, k, 1, 2);
        sp__v3 p = sp__v3_make(u[0] - 0.5f, u[1] - 0.5f, u[2] - 0.5f);
        float z = 2 * u[3] - 1, phi = 6.2831853f * u[4], r = sqrtf(fmaxf(0, 1 - z * z));
        sp__v3 nn = sp__v3_make(r * cosf(phi), r * sinf(phi), z);
        memset(&h[i], 0, sizeof h[i]);
        h[i].p_object = h[i].p_world = p;
        h[i].n_object = h[i].ng_world = h[i].ns_world = nn;
        h[i].height_object = h[i].height_world = u[2];
        h[i].to_world = h[i].to_object = &identity;
    }
}

static sp__bsdf_params plain(void)
{
    sp__bsdf_params b;
    b.base_color = sp__v3_make(0.8f, 0.8f, 0.78f);
    b.metallic = 0.5f;
    b.roughness = 0.35f;
    b.specular = 0.5f;
    b.ior = 1.46f;
    b.transmission = 0;
    return b;
}

static void per_point(size_t n)
{
    sp__effect_hit *h = malloc(n * sizeof *h);
    if (!h)
        return;
    make_hits(h, n);
    volatile float sink = 0;
    /* plain material: parameters, BSDF setup, one evaluation */
    double best = INFINITY;
    for (int rep = 0; rep < 3; rep++) {
        double t0 = thread_cpu();
        float acc = 0;
        for (size_t i = 0; i < n; i++) {
            sp__bsdf_params b = plain();
            b.roughness += 1e-9f * (float)(i & 7);
            sp__bsdf bs;
            sp__bsdf_init(&bs, &b);
            float pdf;
            sp__v3 wo = sp__v3_make(0.3f, 0.1f, 0.95f), wi = sp__v3_make(-0.2f, 0.4f, 0.89f);
            acc += sp__bsdf_eval(&bs, wo, wi, &pdf).x;
        }
        sink += acc;
        double t = thread_cpu() - t0;
        best = t < best ? t : best;
    }
    printf("  %-26s %8.1f ns per shading point\n", "plain (bsdf init + eval)", 1e9 * best / n);
    for (int t = 0; t < SP__EFFECT_COUNT; t++) {
        sp__effect_params e;
        sp__effect_params_default((sp__effect_type)t, &e);
        best = INFINITY;
        size_t covered = 0;
        for (int rep = 0; rep < 3; rep++) {
            double t0 = thread_cpu();
            float acc = 0;
            covered = 0;
            for (size_t i = 0; i < n; i++) {
                sp__bsdf_params b = plain();
                sp__v3 ns = h[i].ns_world;
                int changed = 0;
                float m = sp__effect_apply(&e, &h[i], &b, &ns, &changed);
                covered += m > 0;
                acc += b.roughness + ns.x;
            }
            sink += acc;
            double dt = thread_cpu() - t0;
            best = dt < best ? dt : best;
        }
        printf("  %-26s %8.1f ns per evaluation  (mask > 0 at %4.1f%% of the points)\n",
               sp__effect_type_name((sp__effect_type)t), 1e9 * best / n, 100.0 * covered / n);
    }
    (void)sink;
    free(h);
}

static const char *const scene_fmt =
    "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    "<scene format=\"1\" scenario=\"bench\" database=\"synthpipe default\" index=\"0\">\n"
    "  <sample sequence=\"sobol\" seed=\"0\" point=\"0\" dimensions=\"1\">0</sample>\n"
    "  <parameters/>\n"
    "  <image width=\"%d\" height=\"%d\" spp=\"32\" max_bounces=\"8\"/>\n"
    "  <camera projection=\"perspective\" fov=\"40\">\n"
    "    <position>2 -1.6 1.2</position>\n    <target>0 0 0</target>\n    <up>0 0 1</up>\n"
    "    <matrix>0.62469504755442429 -0.27056395893073226 0.73250357001060138 2 "
    "0.78086880944303036 0.21645116714458582 -0.58600285600848116 -1.6 "
    "0 0.93804003689924883 0.34649052998999349 1.2 0 0 0 1</matrix>\n"
    "  </camera>\n"
    "  <environment id=\"studio\" file=\"hdri/studio.exr\" rotation=\"0\" intensity=\"1\"/>\n"
    "  <object name=\"thing\" instance=\"1\" model=\"crate\" class=\"crate\" class_id=\"9\">\n"
    "    <primitive shape=\"cube\" size=\"1\"/>\n"
    "    <transform>1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1</transform>\n"
    "    <slot name=\"body\" material=\"plastic_white\" rule=\"fixed\">\n"
    "      <base_color value=\"0.8 0.8 0.78\"/><metallic value=\"0.5\"/>\n"
    "      <roughness value=\"0.35\"/><specular value=\"0.5\"/><ior value=\"1.46\"/>\n"
    "      <transmission value=\"0\"/><emission color=\"0 0 0\" strength=\"0\"/>\n"
    "      <alpha value=\"1\"/><normal strength=\"1\"/>\n%s"
    "    </slot>\n  </object>\n</scene>\n";

static double render_seconds(sp_renderer *r, const char *effects, int size, double *cpu)
{
    *cpu = INFINITY;
    char *xml = malloc(8192);
    snprintf(xml, 8192, scene_fmt, size, size, effects);
    double best = INFINITY;
    for (int rep = 0; rep < 2; rep++) {
        sp_diagnostics *d;
        sp_diagnostics_new(&d);
        sp_frame *f;
        if (sp_frame_load_memory(r, xml, strlen(xml), "bench.xml", d, &f) != SP_OK) {
            sp_diagnostics_print(d, stderr);
            sp_diagnostics_free(d);
            free(xml);
            return NAN;
        }
        sp_diagnostics_free(d);
        double t0 = now(), c0 = process_cpu();
        sp_frame_render(f, 0, NULL, NULL);
        double t = now() - t0, c = process_cpu() - c0;
        best = t < best ? t : best;
        *cpu = c < *cpu ? c : *cpu;
        sp_frame_free(f);
    }
    free(xml);
    return best;
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    double load[3] = {0};
    FILE *la = fopen("/proc/loadavg", "r");
    if (la) {
        if (fscanf(la, "%lf %lf %lf", &load[0], &load[1], &load[2]) != 3)
            load[0] = -1;
        fclose(la);
    }
    printf("bench_effects%s (load average %.2f)\n", quick ? " --quick" : "", load[0]);
    size_t n = quick ? (size_t)1 << 17 : (size_t)1 << 20;
    printf("per shading point, %zu points, 1 thread:\n", n);
    per_point(n);

    int size = quick ? 160 : 320;
    sp_diagnostics *d;
    sp_diagnostics_new(&d);
    sp_database *db;
    if (sp_database_open(SP_SOURCE_DIR "/materials_db", d, &db) != SP_OK) {
        sp_diagnostics_print(d, stderr);
        return 1;
    }
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    sp_renderer *r;
    if (sp_renderer_new(db, &opt, &r) != SP_OK)
        return 1;
    static const struct { const char *name, *xml; } cases[] = {
        {"plain", ""},
        {"dirt", "      <effect type=\"dirt\"/>\n"},
        {"rust", "      <effect type=\"rust\"/>\n"},
        {"scratches", "      <effect type=\"scratches\"/>\n"},
        {"icing", "      <effect type=\"icing\"/>\n"},
        {"all four", "      <effect type=\"dirt\"/>\n      <effect type=\"rust\"/>\n"
                     "      <effect type=\"scratches\"/>\n      <effect type=\"icing\"/>\n"},
    };
    printf("per image, cube %dx%d, 32 spp, max 8 bounces, all threads (best of 2):\n", size, size);
    double base = 0, base_cpu = 0;
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        double cpu;
        double s = render_seconds(r, cases[k].xml, size, &cpu);
        if (k == 0)
            base = s, base_cpu = cpu;
        printf("  %-10s %7.3f s wall (x%.3f)  %7.3f CPU s (x%.3f)\n", cases[k].name, s, s / base,
               cpu, cpu / base_cpu);
    }
    sp_renderer_free(r);
    sp_database_free(db);
    sp_diagnostics_free(d);
    return 0;
}
