/*
 * bench_amodal - the cost of the amodal passes (render/amodal.h: every
 * annotated object traced alone on the pixel grid, over its projected box in
 * the overscan window) relative to the frame's render.  Prints figures;
 * never a test (the figures depend on the machine and the run).
 *
 * Scenes (bundled materials_db), resolved in memory, rendered with
 * sp_frame_render at their own image settings:
 *   default      samples 0-7 of scenarios/default.xml (one object each)
 *   car-hdri     samples 0-3 of scenarios/car-hdri.xml, split train
 *   clutter N    N objects of the default database (N = 4, 16, 48) at
 *                random places in a 6 m x 6 m square, seen from 6-9 m,
 *                320x240, 32 spp
 * For each: the render time (sp_frame_render, the amodal passes included),
 * then the amodal passes alone (dropped and recomputed, best of 3), both with
 * 1 thread and with all threads; printed per frame (mean over the samples),
 * wall-clock and CPU time of the process (all threads: robust against a busy
 * machine), with the ratio amodal / (render - amodal), i.e. relative to the
 * rest of the frame's render, and the CPU time per object.
 *
 * Usage: bench_amodal [--quick]   (--quick: 2 samples per scene, N <= 16)
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "render/render_internal.h"
#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void die(const char *what, const char *msg)
{
    fprintf(stderr, "bench_amodal: %s%s%s\n", what, msg ? ": " : "", msg ? msg : "");
    exit(1);
}

typedef struct figures {
    double render, amodal;         /* wall seconds, summed over the samples */
    double render_cpu, amodal_cpu; /* CPU seconds of the process (all threads) */
    size_t objects;
} figures;

static void run_scene(sp_database *db, const char *label, const char *path, const char *split,
                      unsigned samples, unsigned all_threads)
{
    sp_diagnostics *diag;
    sp_diagnostics_new(&diag);
    sp_scenario *scn;
    sp_sampler *smp;
    sp_sampler_options so = SP_SAMPLER_OPTIONS_DEFAULT;
    so.split = split;
    if (sp_scenario_load(path, diag, &scn) != SP_OK ||
        sp_sampler_new(scn, db, &so, diag, &smp) != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        die("cannot sample", path);
    }
    unsigned tcs[2] = {1, all_threads};
    for (int tc = 0; tc < 2; tc++) {
        if (tc == 1 && all_threads == 1)
            break;
        sp_render_options ro = SP_RENDER_OPTIONS_DEFAULT;
        ro.threads = tcs[tc];
        sp_renderer *r;
        if (sp_renderer_new(db, &ro, &r) != SP_OK)
            die("sp_renderer_new", NULL);
        figures fg = {0, 0, 0, 0, 0};
        uint32_t w = 0, h = 0, spp = 0;
        for (unsigned s = 0; s < samples; s++) {
            sp_scene *scene;
            const char *xml;
            size_t len;
            if (sp_sampler_resolve(smp, s, &scene) != SP_OK ||
                sp_scene_xml(scene, &xml, &len) != SP_OK)
                die("cannot resolve a sample", path);
            sp_frame *f;
            if (sp_frame_load_memory(r, xml, len, "bench", diag, &f) != SP_OK) {
                sp_diagnostics_print(diag, stderr);
                die("sp_frame_load_memory", NULL);
            }
            double t0 = now(), c0 = cpu();
            if (sp_frame_render(f, 0, NULL, NULL) != SP_OK)
                die("sp_frame_render", NULL);
            fg.render += now() - t0;
            fg.render_cpu += cpu() - c0;
            double best = INFINITY, best_cpu = INFINITY;
            for (int rep = 0; rep < 3; rep++) {
                sp__frame_amodal_free(f);
                t0 = now();
                c0 = cpu();
                if (sp__frame_amodal(f) != SP_OK)
                    die("sp__frame_amodal", NULL);
                double dt = now() - t0, dc = cpu() - c0;
                best = dt < best ? dt : best;
                best_cpu = dc < best_cpu ? dc : best_cpu;
            }
            fg.amodal += best;
            fg.amodal_cpu += best_cpu;
            fg.objects += f->object_count;
            sp_frame_size(f, &w, &h);
            spp = sp_frame_samples(f);
            sp_frame_free(f);
            sp_scene_free(scene);
        }
        double rn = fg.render / samples, am = fg.amodal / samples;
        double rc = fg.render_cpu / samples, ac = fg.amodal_cpu / samples;
        printf("%-10s %ux%u %2u spp  threads %u  wall: render %7.1f ms, amodal %6.2f ms = %5.2f %%"
               "  cpu: render %7.1f ms, amodal %6.2f ms = %5.2f %%  (%.1f objects, "
               "%.3f ms cpu per object)\n",
               label, w, h, spp, tcs[tc], 1e3 * rn, 1e3 * am, 100.0 * am / (rn - am), 1e3 * rc,
               1e3 * ac, 100.0 * ac / (rc - ac), (double)fg.objects / samples,
               fg.objects ? 1e3 * fg.amodal_cpu / fg.objects : 0.0);
        sp_renderer_free(r);
    }
    sp_sampler_free(smp);
    sp_scenario_free(scn);
    sp_diagnostics_free(diag);
}

static char *clutter_scenario(unsigned n)
{
    static const char *const classes = "crate ball cup book tv road_sign tire table chair";
    size_t cap = 4096 + (size_t)n * 512;
    char *s = malloc(cap);
    if (!s)
        die("out of memory", NULL);
    size_t k = (size_t)snprintf(s, cap,
        "<?xml version=\"1.0\"?>\n<scenario format=\"1\" name=\"clutter\">\n"
        "  <sampling samples=\"64\" seed=\"4\" sequence=\"sobol-owen\"/>\n"
        "  <image width=\"320\" height=\"240\" spp=\"32\"/>\n");
    for (unsigned i = 0; i < n; i++)
        k += (size_t)snprintf(s + k, cap - k,
            "  <object name=\"o%u\"><model classes=\"%s\"/><material slot=\"*\"/>"
            "<x><uniform min=\"-3\" max=\"3\"/></x><y><uniform min=\"-3\" max=\"3\"/></y>"
            "<yaw><uniform min=\"0\" max=\"360\"/></yaw></object>\n", i, classes);
    snprintf(s + k, cap - k,
        "  <environment><rotation><uniform min=\"0\" max=\"360\"/></rotation></environment>\n"
        "  <camera><azimuth><uniform min=\"0\" max=\"360\"/></azimuth>"
        "<elevation><uniform min=\"20\" max=\"60\"/></elevation>"
        "<distance><uniform min=\"6\" max=\"9\"/></distance><fov><fixed value=\"50\"/></fov></camera>\n"
        "</scenario>\n");
    return s;
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    unsigned all = cores > 0 ? (unsigned)cores : 1;
    sp_diagnostics *diag;
    sp_diagnostics_new(&diag);
    sp_database *db;
    if (sp_database_open(SP_SOURCE_DIR "/materials_db", diag, &db) != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        die("cannot open", SP_SOURCE_DIR "/materials_db");
    }
    unsigned samples = quick ? 2 : 8;
    printf("bench_amodal: %u hardware threads; figures: mean per frame\n", all);
    run_scene(db, "default", SP_SOURCE_DIR "/scenarios/default.xml", NULL, samples, all);
    run_scene(db, "car-hdri", SP_SOURCE_DIR "/scenarios/car-hdri.xml", "train",
              quick ? 2 : 4, all);
    const unsigned counts[] = {4, 16, 48};
    char tmpl[] = "/tmp/bench_amodal_XXXXXX";
    if (!mkdtemp(tmpl))
        die("mkdtemp", NULL);
    for (size_t i = 0; i < sizeof counts / sizeof *counts; i++) {
        if (quick && counts[i] > 16)
            break;
        char path[256], label[32];
        snprintf(path, sizeof path, "%s/clutter.xml", tmpl);
        snprintf(label, sizeof label, "clutter %u", counts[i]);
        char *xml = clutter_scenario(counts[i]);
        FILE *fp = fopen(path, "w");
        if (!fp || fputs(xml, fp) < 0 || fclose(fp) != 0)
            die("cannot write", path);
        free(xml);
        run_scene(db, label, path, NULL, quick ? 2 : 4, all);
        remove(path);
    }
    rmdir(tmpl);
    sp_database_free(db);
    sp_diagnostics_free(diag);
    return 0;
}
