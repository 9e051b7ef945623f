/*
 * bench_graph - the cost of shading a point with a shader-graph material
 * against the plain Principled path (docs/format-graph.md, bench/README.md).
 * Prints figures; never a test.
 *
 * For each material, N shading points on a plane (positions, UVs and view
 * directions from a fixed pseudo-random sequence) are shaded as the path
 * tracer does at a hit: evaluate the material (the VM for graphs), build the
 * BSDF (sp__bsdf_init, or sp__mix_build for a mixture), one evaluation and
 * one sample.  Printed: ns per shading point, best of 5 runs, one thread.
 *
 *   principled (params)   sp__bsdf_params from constants: the parameter path
 *   graph: principled     one Principled BSDF node with constant inputs
 *                         (the VM, then the same plain path)
 *   graph: mix layer      Mix Shader (Layer Weight Fresnel) of Diffuse and
 *                         Glossy: VM + a two-closure mixture
 *   graph: wood + bump    Noise -> ColorRamp -> Principled base colour and
 *                         roughness, Noise -> Bump -> Normal (the noise runs
 *                         three times for the bump)
 *   graph: glossy / glass one Glossy or Glass BSDF (roughness 0.5), GGX
 *     GGX, MULTI_GGX      against Multiscatter GGX (a random walk in eval and
 *                         in sample: render/shader/microfacet_multi.h)
 *
 * Usage: bench_graph [--quick]
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "base/internal.h"
#include "dataset/graph.h"
#include "render/bsdf.h"
#include "render/shader/closure.h"
#include "render/shader/compile.h"
#include "render/shader/svm.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void die(const char *what)
{
    fprintf(stderr, "bench_graph: %s\n", what);
    exit(1);
}

static sp__graph *parse(const char *xml)
{
    sp_diagnostics *d;
    sp_diagnostics_new(&d);
    struct _xmlDoc *doc = sp__xml_read_memory(xml, strlen(xml), "bench.xml", d);
    sp__graph *g = NULL;
    if (!doc || sp__graph_parse(sp__xml_root(doc), "bench.xml", "/tmp", d, &g) != SP_OK) {
        sp_diagnostics_print(d, stderr);
        die("graph");
    }
    sp__xml_free(doc);
    sp_diagnostics_free(d);
    return g;
}

static const char *const graphs[] = {
    NULL,
    "<graph format=\"1\"><node id=\"p\" type=\"BsdfPrincipled\">"
    "<input name=\"Base Color\" value=\"0.8 0.5 0.2 1\"/><input name=\"Roughness\" value=\"0.4\"/>"
    "</node><output surface=\"p.BSDF\"/></graph>",
    "<graph format=\"1\"><node id=\"lw\" type=\"LayerWeight\"><input name=\"Blend\" value=\"0.3\"/></node>"
    "<node id=\"d\" type=\"BsdfDiffuse\"><input name=\"Color\" value=\"0.5 0.1 0.1 1\"/></node>"
    "<node id=\"g\" type=\"BsdfGlossy\"><input name=\"Roughness\" value=\"0.2\"/></node>"
    "<node id=\"m\" type=\"MixShader\"/>"
    "<link from=\"lw.Fresnel\" to=\"m.Fac\"/><link from=\"d.BSDF\" to=\"m.Shader\"/>"
    "<link from=\"g.BSDF\" to=\"m.Shader_001\"/><output surface=\"m.Shader\"/></graph>",
    "<graph format=\"1\"><node id=\"tc\" type=\"TexCoord\"/>"
    "<node id=\"n\" type=\"TexNoise\"><input name=\"Scale\" value=\"4\"/><input name=\"Detail\" value=\"4\"/></node>"
    "<node id=\"r\" type=\"ValToRGB\"><ramp><stop position=\"0.3\" color=\"0.2 0.09 0.03 1\"/>"
    "<stop position=\"0.7\" color=\"0.45 0.24 0.1 1\"/></ramp></node>"
    "<node id=\"b\" type=\"Bump\"><input name=\"Strength\" value=\"0.3\"/></node>"
    "<node id=\"p\" type=\"BsdfPrincipled\"/>"
    "<link from=\"tc.Object\" to=\"n.Vector\"/><link from=\"n.Fac\" to=\"r.Fac\"/>"
    "<link from=\"r.Color\" to=\"p.Base Color\"/><link from=\"n.Fac\" to=\"p.Roughness\"/>"
    "<link from=\"n.Fac\" to=\"b.Height\"/><link from=\"b.Normal\" to=\"p.Normal\"/>"
    "<output surface=\"p.BSDF\"/></graph>",
#define ONE(type, dist, extra)                                                                  \
    "<graph format=\"1\"><node id=\"g\" type=\"" type "\"><prop name=\"distribution\" value=\"" dist \
    "\"/><input name=\"Roughness\" value=\"0.5\"/>" extra "</node><output surface=\"g.BSDF\"/></graph>"
    ONE("BsdfGlossy", "GGX", ""),
    ONE("BsdfGlossy", "MULTI_GGX", ""),
    ONE("BsdfGlass", "GGX", "<input name=\"IOR\" value=\"1.45\"/>"),
    ONE("BsdfGlass", "MULTI_GGX", "<input name=\"IOR\" value=\"1.45\"/>"),
#undef ONE
};
static const char *const names[] = {"principled (params)", "graph: principled",
                                    "graph: mix layer", "graph: wood + bump",
                                    "graph: glossy GGX", "graph: glossy MULTI_GGX",
                                    "graph: glass GGX", "graph: glass MULTI_GGX"};
#define NGRAPHS ((int)(sizeof graphs / sizeof graphs[0]))

static const sp__xform identity = {{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}};

int main(int argc, char **argv)
{
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    const int N = quick ? 20000 : 200000;
    float *pts = malloc((size_t)N * 8 * sizeof *pts);
    if (!pts)
        die("out of memory");
    uint64_t s = 12345;
    for (int i = 0; i < N * 8; i++) {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        pts[i] = (float)((s >> 40) & 0xFFFFFF) / 16777216.0f;
    }
    printf("bench_graph: %d shading points per run, best of 5, 1 thread\n", N);
    double base = 0;
    volatile float sink = 0;
    for (int gi = 0; gi < NGRAPHS; gi++) {
        sp__graph *g = graphs[gi] ? parse(graphs[gi]) : NULL;
        sp__program *p = NULL;
        if (g) {
            sp_diagnostics *d;
            sp_diagnostics_new(&d);
            if (sp__program_compile(g, "bench", d, &p) != SP_OK) {
                sp_diagnostics_print(d, stderr);
                die("compile");
            }
            sp_diagnostics_free(d);
        }
        double best = INFINITY;
        for (int rep = 0; rep < 5; rep++) {
            double t0 = now();
            for (int i = 0; i < N; i++) {
                const float *q = pts + 8 * i;
                sp__v3 wo = sp__v3_normalize(sp__v3_make(q[2] - 0.5f, q[3] - 0.5f, 0.2f + q[4]));
                sp__v3 wi = sp__v3_normalize(sp__v3_make(q[5] - 0.5f, q[6] - 0.5f, 0.1f + q[7]));
                float u[3] = {q[5], q[6], q[7]}, pdf;
                unsigned flags;
                sp__v3 w, f, dir;
                sp__bsdf b;
                sp__bsdf_params bp;
                if (!p) {
                    bp.base_color = sp__v3_make(0.8f, 0.5f, 0.2f);
                    bp.metallic = 0;
                    bp.roughness = 0.4f;
                    bp.specular = 0.5f;
                    bp.ior = 1.45f;
                    bp.transmission = 0;
                    sp__bsdf_init(&b, &bp);
                    f = sp__bsdf_eval(&b, wo, wi, &pdf);
                    w = sp__bsdf_sample(&b, wo, u, &dir, &pdf, &flags);
                } else {
                    sp__svm_ctx c;
                    memset(&c, 0, sizeof c);
                    c.P = sp__v3_make(q[0] * 4 - 2, q[1] * 4 - 2, 0);
                    c.N = c.Ng = sp__v3_make(0, 0, 1);
                    c.I = wo;
                    c.dpdu = sp__v3_make(1, 0, 0);
                    c.dpdv = sp__v3_make(0, 1, 0);
                    c.uv[0] = q[0];
                    c.uv[1] = q[1];
                    c.to_world = c.to_object = &identity;
                    c.bbox_min = sp__v3_make(-2, -2, -1);
                    c.bbox_max = sp__v3_make(2, 2, 1);
                    c.bump_step = 1e-3f;
                    sp__svm_result r;
                    sp__svm_eval(p, &c, &r);
                    if (r.closure_count == 1 && r.closures[0].type == SP__CL_PRINCIPLED &&
                        r.closures[0].weight.x == 1.0f) {
                        sp__bsdf_init(&b, &r.closures[0].p);
                        f = sp__bsdf_eval(&b, wo, wi, &pdf);
                        w = sp__bsdf_sample(&b, wo, u, &dir, &pdf, &flags);
                    } else {
                        sp__mix m;
                        sp__mix_build(&m, r.closures, r.closure_count, c.Ng, wo);
                        f = sp__mix_eval(&m, wo, wi, &pdf);
                        w = sp__mix_sample(&m, wo, u, &dir, &pdf, &flags);
                    }
                }
                sink += f.x + w.y;
            }
            double dt = now() - t0;
            if (dt < best)
                best = dt;
        }
        double ns = best / N * 1e9;
        if (gi == 0)
            base = ns;
        printf("  %-22s %7.1f ns per shading point   (x%.2f of the parameter path)%s\n", names[gi],
               ns, ns / base, p ? "" : "");
        if (p)
            printf("  %-22s %zu instructions, %zu constants, %u registers\n", "", p->code_count,
                   p->constant_count, (unsigned)p->reg_count);
        sp__program_free(p);
        sp__graph_free(g);
    }
    (void)sink;
    free(pts);
    sp__xml_cleanup();
    return 0;
}
