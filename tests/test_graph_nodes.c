/*
 * test_graph_nodes.c - the VM's wiring of the texture and converter nodes
 * (render/shader/svm.c): each node is fed from the point's object
 * coordinate (so nothing is folded away), its output read back through an
 * Emission colour, and compared with a direct call of the function library
 * (tex_procedural.h, node_math.h, node_color.h, which are checked against
 * Blender by graph-tex's and graph-conv's tests) with the same inputs: a
 * socket fed to the wrong argument, a wrong output or a wrong enum shows.
 * Also the constant-folded path gives the same values as the VM.
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "dataset/graph.h"
#include "render/shader/compile.h"
#include "render/shader/node_color.h"
#include "render/shader/node_math.h"
#include "render/shader/svm.h"
#include "render/shader/tex_procedural.h"

static const sp__xform identity = {{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}};

/* Evaluates `nodes` (node "t" is the node under test, fed by "tc"/"sx") with
 * t's output `out` linked to an Emission colour; returns the emission at
 * object position P. */
static sp__v3 run(const char *nodes, const char *links, const char *out, sp__v3 P)
{
    char xml[8192];
    snprintf(xml, sizeof xml,
             "<graph format=\"1\"><node id=\"tc\" type=\"TexCoord\"/>"
             "<node id=\"sx\" type=\"SeparateXYZ\"/>%s"
             "<node id=\"e\" type=\"Emission\"><input name=\"Strength\" value=\"1\"/></node>"
             "<link from=\"tc.Object\" to=\"sx.Vector\"/>%s"
             "<link from=\"t.%s\" to=\"e.Color\"/><output surface=\"e.Emission\"/></graph>",
             nodes, links, out);
    sp_diagnostics *d;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    struct _xmlDoc *doc = sp__xml_read_memory(xml, strlen(xml), "g.xml", d);
    assert_non_null(doc);
    sp__graph *g = NULL;
    sp_status st = sp__graph_parse(sp__xml_root(doc), "g.xml", "/tmp", d, &g);
    sp__program *p = NULL;
    if (st == SP_OK)
        st = sp__program_compile(g, "m", d, &p);
    if (st != SP_OK)
        sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_OK);
    sp__svm_ctx c;
    memset(&c, 0, sizeof c);
    c.P = P;
    c.N = c.Ng = sp__v3_make(0, 0, 1);
    c.I = c.N;
    c.dpdu = sp__v3_make(1, 0, 0);
    c.dpdv = sp__v3_make(0, 1, 0);
    c.to_world = c.to_object = &identity;
    c.bbox_min = sp__v3_make(-1, -1, -1);
    c.bbox_max = sp__v3_make(1, 1, 1);
    c.bump_step = 1e-3f;
    sp__svm_result r;
    sp__svm_eval(p, &c, &r);
    sp__program_free(p);
    sp__graph_free(g);
    sp__xml_free(doc);
    sp_diagnostics_free(d);
    return r.emission;
}

static void near3(sp__v3 a, sp__v3 b, const char *what)
{
    float e = fmaxf(fabsf(a.x - b.x), fmaxf(fabsf(a.y - b.y), fabsf(a.z - b.z)));
    if (!(e <= 1e-6f * fmaxf(1.0f, fmaxf(fabsf(b.x), fmaxf(fabsf(b.y), fabsf(b.z))))))
        fprintf(stderr, "%s: VM (%g %g %g), function (%g %g %g)\n", what, a.x, a.y, a.z, b.x, b.y,
                b.z);
    assert_true(e <= 1e-6f * fmaxf(1.0f, fmaxf(fabsf(b.x), fmaxf(fabsf(b.y), fabsf(b.z)))));
}

static sp__v3 f3(float v) { return sp__v3_make(v, v, v); }

#define PTS 5
static const float pts[PTS][3] = {
    {0.1f, 0.2f, 0.3f}, {-0.7f, 0.45f, 0.05f}, {0.33f, -0.9f, 0.6f}, {0.8f, 0.8f, -0.2f},
    {-0.25f, -0.4f, -0.75f}};

static void test_converters(void **state)
{
    (void)state;
    for (int i = 0; i < PTS; i++) {
        sp__v3 P = sp__v3_make(pts[i][0], pts[i][1], pts[i][2]);
        float x = P.x, y = P.y, z = P.z;
        sp__v3 want, got;
        /* Math MULTIPLY_ADD (x, 2, y) with clamp */
        got = run("<node id=\"t\" type=\"Math\"><prop name=\"operation\" value=\"MULTIPLY_ADD\"/>"
                  "<prop name=\"use_clamp\" value=\"1\"/><input name=\"Value_001\" value=\"2\"/></node>",
                  "<link from=\"sx.X\" to=\"t.Value\"/><link from=\"sx.Y\" to=\"t.Value_002\"/>",
                  "Value", P);
        near3(got, f3(sp__svm_math(SP__SVM_MATH_MULTIPLY_ADD, x, 2, y, 1)), "Math");
        /* Vector Math CROSS_PRODUCT and its float output (DOT_PRODUCT) */
        got = run("<node id=\"t\" type=\"VectorMath\"><prop name=\"operation\" value=\"CROSS_PRODUCT\"/>"
                  "<input name=\"Vector_001\" value=\"0.3 -1 2\"/></node>",
                  "<link from=\"tc.Object\" to=\"t.Vector\"/>", "Vector", P);
        sp__svm_vector_math(SP__SVM_VMATH_CROSS_PRODUCT, P, sp__v3_make(0.3f, -1, 2), f3(0), 1, &want,
                            NULL);
        near3(got, want, "VectorMath cross");
        got = run("<node id=\"t\" type=\"VectorMath\"><prop name=\"operation\" value=\"DOT_PRODUCT\"/>"
                  "<input name=\"Vector_001\" value=\"0.3 -1 2\"/></node>",
                  "<link from=\"tc.Object\" to=\"t.Vector\"/>", "Value", P);
        float fv;
        sp__svm_vector_math(SP__SVM_VMATH_DOT_PRODUCT, P, sp__v3_make(0.3f, -1, 2), f3(0), 1, NULL, &fv);
        near3(got, f3(fv), "VectorMath dot");
        /* Map Range SMOOTHSTEP */
        got = run("<node id=\"t\" type=\"MapRange\"><prop name=\"interpolation_type\" value=\"SMOOTHSTEP\"/>"
                  "<input name=\"From Min\" value=\"-1\"/><input name=\"To Max\" value=\"3\"/></node>",
                  "<link from=\"sx.X\" to=\"t.Value\"/>", "Result", P);
        near3(got, f3(sp__svm_map_range(SP__SVM_MAP_RANGE_SMOOTHSTEP, x, -1, 1, 0, 3, 4, 1)), "MapRange");
        /* Clamp RANGE */
        got = run("<node id=\"t\" type=\"Clamp\"><prop name=\"clamp_type\" value=\"RANGE\"/>"
                  "<input name=\"Min\" value=\"0.5\"/><input name=\"Max\" value=\"-0.2\"/></node>",
                  "<link from=\"sx.Z\" to=\"t.Value\"/>", "Result", P);
        near3(got, f3(sp__svm_clamp(SP__SVM_CLAMP_RANGE, z, 0.5f, -0.2f)), "Clamp");
        /* Mix (RGBA, OVERLAY, factor x) and MixRGB SCREEN */
        got = run("<node id=\"t\" type=\"Mix\"><prop name=\"data_type\" value=\"RGBA\"/>"
                  "<prop name=\"blend_type\" value=\"OVERLAY\"/>"
                  "<input name=\"B_Color\" value=\"0.2 0.7 0.4 1\"/></node>",
                  "<link from=\"sx.Y\" to=\"t.Factor_Float\"/><link from=\"tc.Generated\" to=\"t.A_Color\"/>",
                  "Result_Color", P);
        sp__v3 gen = sp__v3_make(0.5f * x + 0.5f, 0.5f * y + 0.5f, 0.5f * z + 0.5f);
        near3(got, sp__svm_mix_color(SP__SVM_MIX_OVERLAY, y, gen, sp__v3_make(0.2f, 0.7f, 0.4f), 1, 0),
              "Mix RGBA");
        got = run("<node id=\"t\" type=\"Mix\"><prop name=\"data_type\" value=\"VECTOR\"/>"
                  "<prop name=\"factor_mode\" value=\"NON_UNIFORM\"/>"
                  "<input name=\"B_Vector\" value=\"2 3 4\"/></node>",
                  "<link from=\"tc.Generated\" to=\"t.Factor_Vector\"/><link from=\"tc.Object\" to=\"t.A_Vector\"/>",
                  "Result_Vector", P);
        near3(got, sp__svm_mix_vector_non_uniform(gen, P, sp__v3_make(2, 3, 4), 1), "Mix vector");
        got = run("<node id=\"t\" type=\"MixRGB\"><prop name=\"blend_type\" value=\"SCREEN\"/>"
                  "<input name=\"Color2\" value=\"0.9 0.1 0.3 1\"/></node>",
                  "<link from=\"sx.Z\" to=\"t.Fac\"/><link from=\"tc.Generated\" to=\"t.Color1\"/>",
                  "Color", P);
        near3(got, sp__svm_mix_color(SP__SVM_MIX_SCREEN, z, gen, sp__v3_make(0.9f, 0.1f, 0.3f), 1, 0),
              "MixRGB");
        /* colour nodes */
        got = run("<node id=\"t\" type=\"HueSaturation\"><input name=\"Hue\" value=\"0.3\"/>"
                  "<input name=\"Saturation\" value=\"1.4\"/><input name=\"Value\" value=\"0.8\"/>"
                  "<input name=\"Fac\" value=\"0.9\"/></node>",
                  "<link from=\"tc.Generated\" to=\"t.Color\"/>", "Color", P);
        near3(got, sp__svm_hue_saturation_value(0.3f, 1.4f, 0.8f, 0.9f, gen), "HueSaturation");
        got = run("<node id=\"t\" type=\"BrightContrast\"><input name=\"Bright\" value=\"0.1\"/>"
                  "<input name=\"Contrast\" value=\"0.4\"/></node>",
                  "<link from=\"tc.Generated\" to=\"t.Color\"/>", "Color", P);
        near3(got, sp__svm_bright_contrast(gen, 0.1f, 0.4f), "BrightContrast");
        got = run("<node id=\"t\" type=\"Gamma\"><input name=\"Gamma\" value=\"2.2\"/></node>",
                  "<link from=\"tc.Generated\" to=\"t.Color\"/>", "Color", P);
        near3(got, sp__svm_gamma(gen, 2.2f), "Gamma");
        got = run("<node id=\"t\" type=\"Invert\"><input name=\"Fac\" value=\"0.7\"/></node>",
                  "<link from=\"tc.Generated\" to=\"t.Color\"/>", "Color", P);
        near3(got, sp__svm_invert(0.7f, gen), "Invert");
        got = run("<node id=\"t\" type=\"RGBToBW\"/>", "<link from=\"tc.Generated\" to=\"t.Color\"/>",
                  "Val", P);
        near3(got, f3(sp__svm_rgb_to_bw(gen)), "RGBToBW");
        got = run("<node id=\"t\" type=\"SeparateColor\"><prop name=\"mode\" value=\"HSV\"/></node>",
                  "<link from=\"tc.Generated\" to=\"t.Color\"/>", "Green", P);
        near3(got, f3(sp__svm_separate_color(SP__SVM_COLOR_MODE_HSV, gen).y), "SeparateColor");
        got = run("<node id=\"t\" type=\"CombineHSV\"><input name=\"S\" value=\"0.6\"/>"
                  "<input name=\"V\" value=\"0.9\"/></node>",
                  "<link from=\"sx.X\" to=\"t.H\"/>", "Color", P);
        near3(got, sp__svm_combine_color(SP__SVM_COLOR_MODE_HSV, sp__v3_make(x, 0.6f, 0.9f)),
              "CombineHSV");
        got = run("<node id=\"t\" type=\"Blackbody\"/><node id=\"k\" type=\"Math\">"
                  "<prop name=\"operation\" value=\"MULTIPLY_ADD\"/><input name=\"Value_001\" value=\"3000\"/>"
                  "<input name=\"Value_002\" value=\"4000\"/></node>",
                  "<link from=\"sx.X\" to=\"k.Value\"/><link from=\"k.Value\" to=\"t.Temperature\"/>",
                  "Color", P);
        near3(got, sp__svm_blackbody(x * 3000 + 4000), "Blackbody");
        got = run("<node id=\"t\" type=\"Mapping\"><prop name=\"vector_type\" value=\"TEXTURE\"/>"
                  "<input name=\"Location\" value=\"0.1 0.2 0.3\"/><input name=\"Rotation\" value=\"0.4 0.5 0.6\"/>"
                  "<input name=\"Scale\" value=\"1 2 3\"/></node>",
                  "<link from=\"tc.Object\" to=\"t.Vector\"/>", "Vector", P);
        near3(got, sp__svm_mapping(SP__SVM_MAPPING_TEXTURE, P, sp__v3_make(0.1f, 0.2f, 0.3f),
                                   sp__v3_make(0.4f, 0.5f, 0.6f), sp__v3_make(1, 2, 3)),
              "Mapping");
        /* implicit conversions: a vector into a float socket is the average */
        got = run("<node id=\"t\" type=\"Math\"><prop name=\"operation\" value=\"ADD\"/>"
                  "<input name=\"Value_001\" value=\"0\"/></node>",
                  "<link from=\"tc.Object\" to=\"t.Value\"/>", "Value", P);
        near3(got, f3(sp__svm_vector_to_float(P)), "vector -> float");
    }
}

static void test_textures(void **state)
{
    (void)state;
    for (int i = 0; i < PTS; i++) {
        sp__v3 P = sp__v3_make(pts[i][0], pts[i][1], pts[i][2]);
        float co[3] = {P.x, P.y, P.z}, gco[3] = {0.5f * P.x + 0.5f, 0.5f * P.y + 0.5f, 0.5f * P.z + 0.5f};
        float fac, col[3], pos[3], w, rad;
        sp__v3 got;
        got = run("<node id=\"t\" type=\"TexNoise\"><prop name=\"noise_dimensions\" value=\"4D\"/>"
                  "<input name=\"W\" value=\"0.7\"/><input name=\"Scale\" value=\"3\"/>"
                  "<input name=\"Detail\" value=\"3\"/><input name=\"Roughness\" value=\"0.6\"/>"
                  "<input name=\"Distortion\" value=\"0.4\"/></node>",
                  "<link from=\"tc.Object\" to=\"t.Vector\"/>", "Color", P);
        sp__svm_tex_noise(4, co, 0.7f, 3, 3, 0.6f, 0.4f, &fac, col);
        near3(got, sp__v3_make(col[0], col[1], col[2]), "Noise colour");
        got = run("<node id=\"t\" type=\"TexNoise\"><input name=\"Scale\" value=\"2\"/></node>", "",
                  "Fac", P); /* unlinked vector: Generated */
        sp__svm_tex_noise(3, gco, 0, 2, 2, 0.5f, 0, &fac, NULL);
        near3(got, f3(fac), "Noise fac (generated)");
        got = run("<node id=\"t\" type=\"TexVoronoi\"><prop name=\"feature\" value=\"F2\"/>"
                  "<prop name=\"distance\" value=\"MINKOWSKI\"/><input name=\"Scale\" value=\"4\"/>"
                  "<input name=\"Exponent\" value=\"1.5\"/><input name=\"Randomness\" value=\"0.8\"/></node>",
                  "<link from=\"tc.Object\" to=\"t.Vector\"/>", "Position", P);
        sp__svm_tex_voronoi(3, SP__SVM_VORONOI_F2, SP__SVM_VORONOI_MINKOWSKI, co, 0, 4, 1, 1.5f, 0.8f,
                            &fac, col, pos, &w, &rad);
        near3(got, sp__v3_make(pos[0], pos[1], pos[2]), "Voronoi position");
        got = run("<node id=\"t\" type=\"TexMusgrave\"><prop name=\"musgrave_type\" value=\"RIDGED_MULTIFRACTAL\"/>"
                  "<input name=\"Scale\" value=\"2\"/><input name=\"Detail\" value=\"3\"/>"
                  "<input name=\"Offset\" value=\"0.8\"/><input name=\"Gain\" value=\"1.5\"/></node>",
                  "<link from=\"tc.Object\" to=\"t.Vector\"/>", "Fac", P);
        near3(got, f3(sp__svm_tex_musgrave(3, SP__SVM_MUSGRAVE_RIDGED_MULTIFRACTAL, co, 0, 2, 3, 2, 2,
                                           0.8f, 1.5f)), "Musgrave");
        got = run("<node id=\"t\" type=\"TexWave\"><prop name=\"wave_type\" value=\"RINGS\"/>"
                  "<prop name=\"rings_direction\" value=\"SPHERICAL\"/><prop name=\"wave_profile\" value=\"TRI\"/>"
                  "<input name=\"Scale\" value=\"3\"/><input name=\"Distortion\" value=\"1.5\"/>"
                  "<input name=\"Phase Offset\" value=\"0.3\"/></node>",
                  "<link from=\"tc.Object\" to=\"t.Vector\"/>", "Fac", P);
        sp__svm_tex_wave(SP__SVM_WAVE_RINGS, SP__SVM_WAVE_BANDS_X, SP__SVM_WAVE_RINGS_SPHERICAL,
                         SP__SVM_WAVE_TRI, co, 3, 1.5f, 2, 1, 0.5f, 0.3f, col, &fac);
        near3(got, f3(fac), "Wave");
        got = run("<node id=\"t\" type=\"TexMagic\"><prop name=\"turbulence_depth\" value=\"4\"/>"
                  "<input name=\"Scale\" value=\"2\"/></node>",
                  "<link from=\"tc.Object\" to=\"t.Vector\"/>", "Color", P);
        sp__svm_tex_magic(4, co, 2, 1, col, &fac);
        near3(got, sp__v3_make(col[0], col[1], col[2]), "Magic");
        got = run("<node id=\"t\" type=\"TexBrick\"><prop name=\"offset_frequency\" value=\"3\"/>"
                  "<prop name=\"offset\" value=\"0.3\"/><input name=\"Scale\" value=\"4\"/>"
                  "<input name=\"Mortar Size\" value=\"0.05\"/><input name=\"Bias\" value=\"0.2\"/></node>",
                  "<link from=\"tc.Object\" to=\"t.Vector\"/>", "Color", P);
        const float c1[3] = {0.8f, 0.8f, 0.8f}, c2[3] = {0.2f, 0.2f, 0.2f}, mo[3] = {0, 0, 0};
        sp__svm_tex_brick(0.3f, 3, 1.0f, 2, co, c1, c2, mo, 4, 0.05f, 0.1f, 0.2f, 0.5f, 0.25f, col, &fac);
        near3(got, sp__v3_make(col[0], col[1], col[2]), "Brick");
        got = run("<node id=\"t\" type=\"TexChecker\"><input name=\"Scale\" value=\"3\"/></node>",
                  "<link from=\"tc.Object\" to=\"t.Vector\"/>", "Fac", P);
        sp__svm_tex_checker(co, c1, c2, 3, col, &fac);
        near3(got, f3(fac), "Checker");
        got = run("<node id=\"t\" type=\"TexGradient\"><prop name=\"gradient_type\" value=\"QUADRATIC_SPHERE\"/></node>",
                  "<link from=\"tc.Object\" to=\"t.Vector\"/>", "Fac", P);
        sp__svm_tex_gradient(SP__SVM_GRADIENT_QUADRATIC_SPHERE, co, col, &fac);
        near3(got, f3(fac), "Gradient");
        got = run("<node id=\"t\" type=\"TexWhiteNoise\"><prop name=\"noise_dimensions\" value=\"3D\"/></node>",
                  "<link from=\"tc.Object\" to=\"t.Vector\"/>", "Color", P);
        sp__svm_tex_white_noise(3, co, 0, &fac, col);
        near3(got, sp__v3_make(col[0], col[1], col[2]), "White Noise");
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_converters),
        cmocka_unit_test(test_textures),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
