/*
 * test_graph_render.c - shader-graph materials compiled and rendered
 * (render/shader/compile.c, svm.c, closure.c; docs/format-graph.md):
 *  - the compiler and VM on hand-built graphs with known results (constant
 *    folding, used nodes only, conversions, Fresnel, Mix Shader weights,
 *    exposed inputs, bump from an analytic height);
 *  - a graph that is one Principled BSDF with textures renders exactly
 *    (byte for byte, every pass) like its parameter twin, also with effects;
 *  - Mix Shader of two closures: the furnace (white world, convex object)
 *    gives the weighted colours, and its image is the weighted sum of the
 *    two closures' images (within noise);
 *  - Emission, Holdout and exposed inputs set by a scene's <set>, palettes;
 *  - Object Info Random: the sampler's per-object value (a hash of the sample
 *    and the object, or OBJECT.random), written as <object random>, read
 *    back and rendered (an Emission whose colour is Random shows it).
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
#include "dataset/sequence_internal.h"
#include "dataset/graph.h"
#include "io/exr.h"
#include "render/bsdf.h"
#include "render/mesh.h"
#include "render/render_internal.h"
#include "render/shader/compile.h"
#include "render/shader/hash.h"
#include "render/shader/svm.h"
#include "render/shader/svm_ops.h"
#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "synthpipe/scene.h"
#include "testutil.h"

/* --- compiler and VM on hand-built graphs -------------------------------------- */

static sp__graph *parse(const char *xml)
{
    sp_diagnostics *d;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    struct _xmlDoc *doc = sp__xml_read_memory(xml, strlen(xml), "g.xml", d);
    assert_non_null(doc);
    sp__graph *g = NULL;
    sp_status st = sp__graph_parse(sp__xml_root(doc), "g.xml", "/tmp", d, &g);
    if (st != SP_OK)
        sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_OK);
    sp__xml_free(doc);
    sp_diagnostics_free(d);
    return g;
}

static sp__program *compile(const sp__graph *g)
{
    sp_diagnostics *d;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp__program *p = NULL;
    sp_status st = sp__program_compile(g, "m", d, &p);
    if (st != SP_OK)
        sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_OK);
    sp_diagnostics_free(d);
    return p;
}

static int count_op(const sp__program *p, int op)
{
    int n = 0;
    for (size_t i = 0; i < p->code_count; i++)
        n += p->code[i].op == op;
    return n;
}

static const sp__xform identity = {{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}};

/* A shading point on the plane z = 0 seen from above (I = view). */
static sp__svm_ctx point(sp__v3 P, sp__v3 I)
{
    sp__svm_ctx c;
    memset(&c, 0, sizeof c);
    c.P = P;
    c.N = c.Ng = sp__v3_make(0, 0, 1);
    c.I = sp__v3_normalize(I);
    c.dpdu = sp__v3_make(1, 0, 0);
    c.dpdv = sp__v3_make(0, 1, 0);
    c.uv[0] = P.x;
    c.uv[1] = P.y;
    c.to_world = c.to_object = &identity;
    c.bbox_min = sp__v3_make(-1, -1, -1);
    c.bbox_max = sp__v3_make(1, 1, 1);
    c.bump_step = 1e-3f;
    return c;
}

static void test_folding_and_used_nodes(void **state)
{
    (void)state;
    sp__graph *g = parse(
        "<graph format=\"1\">"
        "<node id=\"v\" type=\"Value\"><output name=\"Value\" value=\"0.2\"/></node>"
        "<node id=\"m\" type=\"Math\"><prop name=\"operation\" value=\"MULTIPLY\"/>"
        "<input name=\"Value_001\" value=\"3\"/></node>"
        "<node id=\"unused\" type=\"TexNoise\"/>"
        "<node id=\"red\" type=\"RGB\"><output name=\"Color\" value=\"1 0 0 1\"/></node>"
        "<node id=\"p\" type=\"BsdfPrincipled\"/>"
        "<link from=\"v.Value\" to=\"m.Value\"/>"
        "<link from=\"m.Value\" to=\"p.Roughness\"/>"
        "<link from=\"red.Color\" to=\"p.Metallic\"/>"
        "<output surface=\"p.BSDF\"/></graph>");
    sp__program *p = compile(g);
    /* folded: no Math, no conversion, no noise (unused); one closure */
    assert_int_equal(count_op(p, SP__OP_MATH), 0);
    assert_int_equal(count_op(p, SP__OP_CONVERT), 0);
    assert_int_equal(count_op(p, SP__OP_TEX_NOISE), 0);
    assert_int_equal(p->code_count, 1);
    sp__svm_ctx c = point(sp__v3_make(0, 0, 0), sp__v3_make(0, 0, 1));
    sp__svm_result r;
    sp__svm_eval(p, &c, &r);
    assert_int_equal(r.closure_count, 1);
    assert_int_equal(r.closures[0].type, SP__CL_PRINCIPLED);
    assert_true(fabsf(r.closures[0].p.roughness - 0.6f) < 1e-6f);
    /* colour -> float: Cycles' luminance of (1, 0, 0) */
    assert_true(fabsf(r.closures[0].p.metallic - 0.2126729f) < 1e-6f);
    assert_true(fabsf(r.closures[0].p.ior - 1.45f) < 1e-6f); /* the socket default */
    sp__program_free(p);
    sp__graph_free(g);
}

/* Object x + z through a Math node: not constant, evaluated per point. */
static void test_vm_per_point(void **state)
{
    (void)state;
    sp__graph *g = parse(
        "<graph format=\"1\">"
        "<node id=\"tc\" type=\"TexCoord\"/>"
        "<node id=\"sx\" type=\"SeparateXYZ\"/>"
        "<node id=\"add\" type=\"Math\"><prop name=\"operation\" value=\"ADD\"/></node>"
        "<node id=\"fr\" type=\"Fresnel\"><input name=\"IOR\" value=\"1.5\"/></node>"
        "<node id=\"p\" type=\"BsdfPrincipled\"/>"
        "<link from=\"tc.Object\" to=\"sx.Vector\"/>"
        "<link from=\"sx.X\" to=\"add.Value\"/><link from=\"sx.Y\" to=\"add.Value_001\"/>"
        "<link from=\"add.Value\" to=\"p.Roughness\"/>"
        "<link from=\"fr.Fac\" to=\"p.Specular\"/>"
        "<link from=\"tc.Generated\" to=\"p.Base Color\"/>"
        "<output surface=\"p.BSDF\"/></graph>");
    sp__program *p = compile(g);
    assert_int_equal(count_op(p, SP__OP_MATH), 1);
    assert_int_equal(count_op(p, SP__OP_TEXCOORD), 1);
    for (int i = 0; i < 4; i++) {
        float x = 0.1f * (float)i, y = 0.05f + 0.2f * (float)i;
        sp__v3 I = sp__v3_make(0.3f * (float)i, 0.1f, 1.0f);
        sp__svm_ctx c = point(sp__v3_make(x, y, 0), I);
        sp__svm_result r;
        sp__svm_eval(p, &c, &r);
        assert_true(fabsf(r.closures[0].p.roughness - (x + y)) < 1e-6f);
        float F = sp__fresnel_dielectric(sp__v3_normalize(I).z, 1.5f);
        assert_true(fabsf(r.closures[0].p.specular - F) < 1e-6f);
        /* generated: the bounding box [-1, 1] mapped to [0, 1] */
        assert_true(fabsf(r.closures[0].p.base_color.x - (0.5f * x + 0.5f)) < 1e-6f);
        assert_true(fabsf(r.closures[0].p.base_color.z - 0.5f) < 1e-6f);
    }
    sp__program_free(p);
    sp__graph_free(g);
}

/* Mix Shader weights (Layer Weight Facing as the factor), Add Shader, an
 * exposed input replaced per slot. */
static void test_mix_weights_and_exposed(void **state)
{
    (void)state;
    sp__graph *g = parse(
        "<graph format=\"1\">"
        "<node id=\"lw\" type=\"LayerWeight\"><input name=\"Blend\" value=\"0.5\"/></node>"
        "<node id=\"d\" type=\"BsdfDiffuse\"><input name=\"Color\" value=\"1 0 0 1\"/></node>"
        "<node id=\"gl\" type=\"BsdfGlossy\"><input name=\"Color\" value=\"0 1 0 1\"/>"
        "<input name=\"Roughness\" value=\"0.3\"/></node>"
        "<node id=\"e\" type=\"Emission\"><input name=\"Color\" value=\"0.5 0.25 1 1\"/>"
        "<input name=\"Strength\" value=\"2\"/></node>"
        "<node id=\"mix\" type=\"MixShader\"/><node id=\"add\" type=\"AddShader\"/>"
        "<link from=\"lw.Facing\" to=\"mix.Fac\"/>"
        "<link from=\"d.BSDF\" to=\"mix.Shader\"/><link from=\"gl.BSDF\" to=\"mix.Shader_001\"/>"
        "<link from=\"mix.Shader\" to=\"add.Shader\"/><link from=\"e.Emission\" to=\"add.Shader_001\"/>"
        "<output surface=\"add.Shader\"/>"
        "<expose name=\"glow\" node=\"e\" socket=\"Strength\" type=\"float\"/>"
        "</graph>");
    sp__program *p = compile(g);
    assert_int_equal(count_op(p, SP__OP_MIXW), 1);
    sp__v3 I = sp__v3_normalize(sp__v3_make(0.6f, 0.0f, 0.8f));
    sp__svm_ctx c = point(sp__v3_make(0, 0, 0), I);
    sp__svm_result r;
    sp__svm_eval(p, &c, &r);
    float facing = 1.0f - 0.8f; /* blend 0.5: 1 - |I.N| */
    assert_int_equal(r.closure_count, 2);
    assert_true(fabsf(r.closures[0].weight.x - (1.0f - facing)) < 1e-6f);
    assert_true(r.closures[0].weight.y == 0.0f);
    assert_true(fabsf(r.closures[1].weight.y - facing) < 1e-6f);
    assert_true(fabsf(r.closures[1].p.roughness - 0.3f) < 1e-6f);
    assert_true(fabsf(r.emission.x - 1.0f) < 1e-6f && fabsf(r.emission.z - 2.0f) < 1e-6f);
    /* the slot sets glow = 4 */
    float *k = malloc(p->constant_count * sizeof *k);
    const char *names[] = {"glow"};
    const float vals[1][4] = {{4, 0, 0, 0}};
    sp__program_constants(p, g, names, vals, 1, k);
    c.constants = k;
    sp__svm_eval(p, &c, &r);
    assert_true(fabsf(r.emission.x - 2.0f) < 1e-6f && fabsf(r.emission.z - 4.0f) < 1e-6f);
    free(k);
    sp__program_free(p);
    sp__graph_free(g);
}

/* Bump of the height h = x on the plane z = 0: Cycles' formula gives
 * normalize((-distance, 0, 1)) for strength 1. */
static void test_bump_analytic(void **state)
{
    (void)state;
    sp__graph *g = parse(
        "<graph format=\"1\">"
        "<node id=\"tc\" type=\"TexCoord\"/><node id=\"sx\" type=\"SeparateXYZ\"/>"
        "<node id=\"b\" type=\"Bump\"><input name=\"Distance\" value=\"0.5\"/></node>"
        "<node id=\"d\" type=\"BsdfDiffuse\"/>"
        "<link from=\"tc.Object\" to=\"sx.Vector\"/><link from=\"sx.X\" to=\"b.Height\"/>"
        "<link from=\"b.Normal\" to=\"d.Normal\"/>"
        "<output surface=\"d.BSDF\"/></graph>");
    sp__program *p = compile(g);
    assert_int_equal(count_op(p, SP__OP_BUMP), 1);
    assert_int_equal(count_op(p, SP__OP_POINT), 3); /* to dPdx, to dPdy, back */
    sp__svm_ctx c = point(sp__v3_make(0.3f, -0.2f, 0), sp__v3_make(0, 0, 1));
    sp__svm_result r;
    sp__svm_eval(p, &c, &r);
    sp__v3 want = sp__v3_normalize(sp__v3_make(-0.5f, 0, 1));
    assert_true(fabsf(r.closures[0].N.x - want.x) < 1e-4f);
    assert_true(fabsf(r.closures[0].N.y) < 1e-4f);
    assert_true(fabsf(r.closures[0].N.z - want.z) < 1e-4f);
    assert_int_equal(r.closures[0].mapped, 1);
    sp__program_free(p);
    sp__graph_free(g);
}

/* Displacement (as bump) of D = (x - 0) * 0.5 * N on the plane: the height
 * D.N = 0.5 x, so the surface normal (every closure's default) tilts to
 * normalize((-0.5, 0, 1)). */
static void test_displacement_as_bump(void **state)
{
    (void)state;
    sp__graph *g = parse(
        "<graph format=\"1\">"
        "<node id=\"tc\" type=\"TexCoord\"/><node id=\"sx\" type=\"SeparateXYZ\"/>"
        "<node id=\"dp\" type=\"Displacement\"><prop name=\"space\" value=\"WORLD\"/>"
        "<input name=\"Midlevel\" value=\"0\"/><input name=\"Scale\" value=\"0.5\"/></node>"
        "<node id=\"g\" type=\"NewGeometry\"/>"
        "<node id=\"d\" type=\"BsdfDiffuse\"/>"
        "<node id=\"e\" type=\"Emission\"/>"
        "<node id=\"add\" type=\"AddShader\"/>"
        "<link from=\"tc.Object\" to=\"sx.Vector\"/><link from=\"sx.X\" to=\"dp.Height\"/>"
        "<link from=\"g.Normal\" to=\"e.Color\"/>"
        "<link from=\"d.BSDF\" to=\"add.Shader\"/><link from=\"e.Emission\" to=\"add.Shader_001\"/>"
        "<output surface=\"add.Shader\" displacement=\"dp.Displacement\"/></graph>");
    sp__program *p = compile(g);
    assert_int_equal(count_op(p, SP__OP_SET_N), 1);
    sp__svm_ctx c = point(sp__v3_make(0.2f, 0.1f, 0), sp__v3_make(0, 0, 1));
    sp__svm_result r;
    sp__svm_eval(p, &c, &r);
    sp__v3 want = sp__v3_normalize(sp__v3_make(-0.5f, 0, 1));
    assert_int_equal(r.closure_count, 1);
    assert_true(fabsf(r.closures[0].N.x - want.x) < 1e-4f && fabsf(r.closures[0].N.z - want.z) < 1e-4f);
    assert_int_equal(r.closures[0].mapped, 1);
    /* the Geometry node sees the displaced normal too (as the emission colour) */
    assert_true(fabsf(r.emission.x - want.x) < 1e-4f && fabsf(r.emission.z - want.z) < 1e-4f);
    sp__program_free(p);
    sp__graph_free(g);
}

/* --- rendering -------------------------------------------------------------------- */

#define DIFFUSE_GRAPH(id, color)                                                              \
    "<material id=\"" id "\" kind=\"universal\" tags=\"" id "\"><graph format=\"1\">"        \
    "<node id=\"d\" type=\"BsdfDiffuse\"><input name=\"Color\" value=\"" color "\"/></node>"  \
    "<output surface=\"d.BSDF\"/></graph></material>\n"

/* A sheet of n x n quads (2 n^2 triangles, (n+1)^2 shared vertices) in
 * z = 0, 2 m square, with normals and UVs, written as dir/rel (.spm). */
#define SHEET_N 120
static void write_sheet(const char *dir, const char *rel, uint32_t n)
{
    sp__mesh m;
    memset(&m, 0, sizeof m);
    m.vertex_count = (n + 1) * (n + 1);
    m.triangle_count = 2 * n * n;
    m.slot_count = 1;
    m.positions = calloc(3 * (size_t)m.vertex_count + 1, sizeof(float));
    m.normals = calloc(3 * (size_t)m.vertex_count, sizeof(float));
    m.uvs = calloc(2 * (size_t)m.vertex_count, sizeof(float));
    m.indices = calloc(3 * (size_t)m.triangle_count, sizeof(uint32_t));
    m.slots = calloc(m.triangle_count, sizeof(uint16_t));
    assert_true(m.positions && m.normals && m.uvs && m.indices && m.slots);
    for (uint32_t j = 0; j <= n; j++)
        for (uint32_t i = 0; i <= n; i++) {
            size_t v = (size_t)j * (n + 1) + i;
            m.positions[3 * v] = 2.0f * i / n - 1;
            m.positions[3 * v + 1] = 2.0f * j / n - 1;
            m.normals[3 * v + 2] = 1;
            m.uvs[2 * v] = (float)i / n;
            m.uvs[2 * v + 1] = (float)j / n;
        }
    size_t t = 0;
    for (uint32_t j = 0; j < n; j++)
        for (uint32_t i = 0; i < n; i++) {
            uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
            uint32_t q[6] = {a, b, c, a, c, d};
            memcpy(m.indices + 3 * t, q, sizeof q);
            t += 2;
        }
    m.bounds_min[0] = m.bounds_min[1] = -1;
    m.bounds_max[0] = m.bounds_max[1] = 1;
    char *path = sp__path_join(dir, rel), *err = NULL;
    assert_non_null(path);
    char *slash = strrchr(path, '/');
    *slash = '\0';
    assert_int_equal(sp__mkdirs(path), SP_OK);
    *slash = '/';
    if (sp__mesh_write(path, &m, &err) != SP_OK)
        fail_msg("%s", err ? err : "sp__mesh_write");
    free(path);
    sp__mesh_free(&m);
}

static char *make_db(void)
{
    char *dir = tu_mkdtemp();
    tu_put(dir, "database.xml",
           "<database format=\"1\" name=\"graph-render\"><class name=\"ball\" id=\"3\" "
           "effects=\"dirt\"/></database>\n");
    float alb[16 * 8 * 3], nrm[16 * 8 * 3], env[16 * 8 * 3];
    for (int y = 0; y < 8; y++)
        for (int x = 0; x < 16; x++) {
            float *a = alb + 3 * (y * 16 + x), *n = nrm + 3 * (y * 16 + x);
            a[0] = 0.1f + 0.05f * (float)x;
            a[1] = 0.2f + 0.08f * (float)y;
            a[2] = 0.6f;
            float tx = 0.3f * sinf(0.8f * (float)x), ty = 0.3f * cosf(1.1f * (float)y);
            n[0] = 0.5f + 0.5f * tx;
            n[1] = 0.5f + 0.5f * ty;
            n[2] = 0.5f + 0.5f * sqrtf(1.0f - tx * tx - ty * ty);
        }
    for (int i = 0; i < 16 * 8 * 3; i++)
        env[i] = 1.0f;
    tu_put_exr(dir, "textures/albedo.exr", 16, 8, alb);
    tu_put_exr(dir, "textures/normal.exr", 16, 8, nrm);
    tu_put_exr(dir, "hdri/white.exr", 16, 8, env);
    tu_put(dir, "environments/white.xml",
           "<environment id=\"white\" file=\"hdri/white.exr\" intensity=\"1\"/>\n");
    tu_put(dir, "materials/twin_param.xml",
           "<material id=\"twin_param\" kind=\"universal\" tags=\"twin_param\">\n"
           "  <base_color><texture file=\"textures/albedo.exr\" colorspace=\"linear\"/></base_color>\n"
           "  <metallic value=\"0.25\"/><roughness value=\"0.35\"/><specular value=\"0.6\"/>\n"
           "  <normal strength=\"0.8\"><texture file=\"textures/normal.exr\" colorspace=\"linear\"/></normal>\n"
           "  <effects accept=\"dirt\"/>\n"
           "</material>\n");
    tu_put(dir, "materials/twin_graph.xml",
           "<material id=\"twin_graph\" kind=\"universal\" tags=\"twin_graph\"><graph format=\"1\">\n"
           "  <node id=\"a\" type=\"TexImage\"><image file=\"textures/albedo.exr\" colorspace=\"linear\"/></node>\n"
           "  <node id=\"n\" type=\"TexImage\"><image file=\"textures/normal.exr\" colorspace=\"non-color\"/></node>\n"
           "  <node id=\"nm\" type=\"NormalMap\"><input name=\"Strength\" value=\"0.8\"/></node>\n"
           "  <node id=\"p\" type=\"BsdfPrincipled\"><input name=\"Metallic\" value=\"0.25\"/>\n"
           "    <input name=\"Roughness\" value=\"0.35\"/><input name=\"Specular\" value=\"0.6\"/></node>\n"
           "  <link from=\"a.Color\" to=\"p.Base Color\"/><link from=\"n.Color\" to=\"nm.Color\"/>\n"
           "  <link from=\"nm.Normal\" to=\"p.Normal\"/>\n"
           "  <output surface=\"p.BSDF\"/></graph><effects accept=\"dirt\"/></material>\n");
    tu_put(dir, "materials/red.xml", DIFFUSE_GRAPH("red", "0.8 0.1 0.05 1"));
    tu_put(dir, "materials/green.xml", DIFFUSE_GRAPH("green", "0.1 0.6 0.2 1"));
    tu_put(dir, "materials/glossy.xml",
           "<material id=\"glossy\" kind=\"universal\" tags=\"glossy\"><graph format=\"1\">"
           "<node id=\"g\" type=\"BsdfGlossy\"><input name=\"Color\" value=\"0.9 0.8 0.3 1\"/>"
           "<input name=\"Roughness\" value=\"0.4\"/></node>"
           "<output surface=\"g.BSDF\"/></graph></material>\n");
    tu_put(dir, "materials/mixed.xml",
           "<material id=\"mixed\" kind=\"universal\" tags=\"mixed\"><graph format=\"1\">"
           "<node id=\"a\" type=\"BsdfDiffuse\"><input name=\"Color\" value=\"0.8 0.1 0.05 1\"/></node>"
           "<node id=\"b\" type=\"BsdfDiffuse\"><input name=\"Color\" value=\"0.1 0.6 0.2 1\"/></node>"
           "<node id=\"m\" type=\"MixShader\"><input name=\"Fac\" value=\"0.3\"/></node>"
           "<link from=\"a.BSDF\" to=\"m.Shader\"/><link from=\"b.BSDF\" to=\"m.Shader_001\"/>"
           "<output surface=\"m.Shader\"/></graph></material>\n");
    tu_put(dir, "materials/mixed_glossy.xml",
           "<material id=\"mixed_glossy\" kind=\"universal\" tags=\"mixed_glossy\"><graph format=\"1\">"
           "<node id=\"a\" type=\"BsdfDiffuse\"><input name=\"Color\" value=\"0.8 0.1 0.05 1\"/></node>"
           "<node id=\"g\" type=\"BsdfGlossy\"><input name=\"Color\" value=\"0.9 0.8 0.3 1\"/>"
           "<input name=\"Roughness\" value=\"0.4\"/></node>"
           "<node id=\"m\" type=\"MixShader\"><input name=\"Fac\" value=\"0.4\"/></node>"
           "<link from=\"a.BSDF\" to=\"m.Shader\"/><link from=\"g.BSDF\" to=\"m.Shader_001\"/>"
           "<output surface=\"m.Shader\"/></graph></material>\n");
    tu_put(dir, "materials/glow.xml",
           "<material id=\"glow\" kind=\"universal\" tags=\"glow\"><graph format=\"1\">"
           "<node id=\"c\" type=\"RGB\"><output name=\"Color\" value=\"0.2 0.4 0.8 1\"/></node>"
           "<node id=\"e\" type=\"Emission\"><input name=\"Strength\" value=\"2.5\"/></node>"
           "<link from=\"c.Color\" to=\"e.Color\"/><output surface=\"e.Emission\"/>"
           "<expose name=\"tint\" node=\"c\" socket=\"Color\" type=\"color\" palette=\"1\"/>"
           "<expose name=\"power\" node=\"e\" socket=\"Strength\" type=\"float\"/>"
           "</graph></material>\n");
    tu_put(dir, "materials/hold.xml",
           "<material id=\"hold\" kind=\"universal\" tags=\"hold\"><graph format=\"1\">"
           "<node id=\"h\" type=\"Holdout\"/><output surface=\"h.Holdout\"/></graph></material>\n");
    tu_put(dir, "materials/clear.xml",
           "<material id=\"clear\" kind=\"universal\" tags=\"clear\"><graph format=\"1\">"
           "<node id=\"t\" type=\"BsdfTransparent\"/><output surface=\"t.BSDF\"/></graph></material>\n");
    tu_put(dir, "materials/glass.xml",
           "<material id=\"glass\" kind=\"universal\" tags=\"glass\"><graph format=\"1\">"
           "<node id=\"g\" type=\"BsdfGlass\"><prop name=\"distribution\" value=\"SHARP\"/>"
           "<input name=\"Color\" value=\"1 1 1 1\"/><input name=\"IOR\" value=\"1.5\"/></node>"
           "<output surface=\"g.BSDF\"/></graph></material>\n");
    tu_put(dir, "materials/camera_only.xml",
           "<material id=\"camera_only\" kind=\"universal\" tags=\"camera_only\"><graph format=\"1\">"
           "<node id=\"lp\" type=\"LightPath\"/>"
           "<node id=\"e\" type=\"Emission\"><input name=\"Color\" value=\"1 0.5 0.25 1\"/></node>"
           "<link from=\"lp.Is Camera Ray\" to=\"e.Strength\"/><output surface=\"e.Emission\"/>"
           "</graph></material>\n");
    tu_put(dir, "materials/rnd.xml",
           "<material id=\"rnd\" kind=\"universal\" tags=\"rnd\"><graph format=\"1\">"
           "<node id=\"oi\" type=\"ObjectInfo\"/><node id=\"e\" type=\"Emission\">"
           "<input name=\"Strength\" value=\"1\"/></node>"
           "<link from=\"oi.Random\" to=\"e.Color\"/><output surface=\"e.Emission\"/>"
           "</graph></material>\n");
    tu_put(dir, "materials/topo.xml",
           "<material id=\"topo\" kind=\"universal\" tags=\"topo\"><graph format=\"1\">"
           "<node id=\"g\" type=\"NewGeometry\"/><node id=\"c\" type=\"CombineXYZ\"/>"
           "<node id=\"e\" type=\"Emission\"><input name=\"Strength\" value=\"1\"/></node>"
           "<link from=\"g.Pointiness\" to=\"c.X\"/><link from=\"g.Random Per Island\" to=\"c.Y\"/>"
           "<link from=\"c.Vector\" to=\"e.Color\"/><output surface=\"e.Emission\"/>"
           "</graph></material>\n");
    /* what reads the UV map's MikkTSpace tangents, and what does not */
    tu_put(dir, "materials/tanuv.xml",
           "<material id=\"tanuv\" kind=\"universal\" tags=\"tanuv\"><graph format=\"1\">"
           "<node id=\"t\" type=\"Tangent\"><prop name=\"direction_type\" value=\"UV_MAP\"/>"
           "</node><node id=\"e\" type=\"Emission\"><input name=\"Strength\" value=\"1\"/></node>"
           "<link from=\"t.Tangent\" to=\"e.Color\"/><output surface=\"e.Emission\"/>"
           "</graph></material>\n");
    tu_put(dir, "materials/aniso_uv.xml",
           "<material id=\"aniso_uv\" kind=\"universal\" tags=\"aniso_uv\"><graph format=\"1\">"
           "<node id=\"t\" type=\"Tangent\"><prop name=\"direction_type\" value=\"UV_MAP\"/>"
           "</node><node id=\"a\" type=\"BsdfAnisotropic\">"
           "<input name=\"Anisotropy\" value=\"0.7\"/></node>"
           "<link from=\"t.Tangent\" to=\"a.Tangent\"/><output surface=\"a.BSDF\"/>"
           "</graph></material>\n");
    tu_put(dir, "materials/aniso.xml",
           "<material id=\"aniso\" kind=\"universal\" tags=\"aniso\"><graph format=\"1\">"
           "<node id=\"a\" type=\"BsdfAnisotropic\"><input name=\"Anisotropy\" value=\"0.7\"/>"
           "</node><output surface=\"a.BSDF\"/></graph></material>\n");
    tu_put(dir, "materials/tanradial.xml",
           "<material id=\"tanradial\" kind=\"universal\" tags=\"tanradial\"><graph format=\"1\">"
           "<node id=\"t\" type=\"Tangent\"/><node id=\"e\" type=\"Emission\">"
           "<input name=\"Strength\" value=\"1\"/></node>"
           "<link from=\"t.Tangent\" to=\"e.Color\"/><output surface=\"e.Emission\"/>"
           "</graph></material>\n");
    tu_put(dir, "materials/nm_object.xml",
           "<material id=\"nm_object\" kind=\"universal\" tags=\"nm_object\"><graph format=\"1\">\n"
           "  <node id=\"n\" type=\"TexImage\"><image file=\"textures/normal.exr\" colorspace=\"non-color\"/></node>\n"
           "  <node id=\"nm\" type=\"NormalMap\"><prop name=\"space\" value=\"OBJECT\"/></node>\n"
           "  <node id=\"d\" type=\"BsdfDiffuse\"/>\n"
           "  <link from=\"n.Color\" to=\"nm.Color\"/><link from=\"nm.Normal\" to=\"d.Normal\"/>\n"
           "  <output surface=\"d.BSDF\"/></graph></material>\n");
    tu_put(dir, "materials/nm_unused.xml",
           "<material id=\"nm_unused\" kind=\"universal\" tags=\"nm_unused\"><graph format=\"1\">\n"
           "  <node id=\"n\" type=\"TexImage\"><image file=\"textures/normal.exr\" colorspace=\"non-color\"/></node>\n"
           "  <node id=\"nm\" type=\"NormalMap\"/><node id=\"d\" type=\"BsdfDiffuse\"/>\n"
           "  <link from=\"n.Color\" to=\"nm.Color\"/>\n"
           "  <output surface=\"d.BSDF\"/></graph></material>\n");
    tu_put(dir, "materials/param_flat.xml",
           "<material id=\"param_flat\" kind=\"universal\" tags=\"param_flat\">\n"
           "  <base_color><texture file=\"textures/albedo.exr\" colorspace=\"linear\"/></base_color>\n"
           "  <normal strength=\"0\"><texture file=\"textures/normal.exr\" colorspace=\"linear\"/></normal>\n"
           "</material>\n");
    tu_put(dir, "models/ball.xml",
           "<model id=\"ball\" class=\"ball\"><primitive shape=\"sphere\" size=\"2\"/>\n"
           "  <slot name=\"surface\" tags=\"twin_param twin_graph red green glossy mixed "
           "mixed_glossy glow hold clear glass camera_only rnd topo\"/></model>\n");
    tu_put(dir, "models/box.xml",
           "<model id=\"box\" class=\"ball\"><primitive shape=\"cube\" size=\"1\"/>\n"
           "  <slot name=\"surface\" tags=\"red topo\"/></model>\n");
    write_sheet(dir, "meshes/sheet.spm", SHEET_N);
    tu_put(dir, "models/sheet.xml",
           "<model id=\"sheet\" class=\"ball\"><mesh file=\"meshes/sheet.spm\"/>\n"
           "  <slot name=\"surface\" tags=\"red topo twin_param twin_graph glossy tanuv "
           "aniso_uv aniso tanradial nm_object nm_unused param_flat\"/></model>\n");
    return dir;
}

typedef tu_ctx ctx;

static int setup(void **state)
{
    return tu_ctx_open(state, make_db());
}

/* Sample 0 of a scenario with the ball wearing `material` (extra: more
 * elements inside the <material> rule, e.g. a palette). */
static char *scene_of(ctx *c, const char *material, const char *extra, const char *env)
{
    char scen[4096];
    snprintf(scen, sizeof scen,
             "<?xml version=\"1.0\"?>\n<scenario format=\"1\" name=\"t\">\n"
             "  <sampling samples=\"1\"/>\n"
             "  <image width=\"40\" height=\"30\" spp=\"%s\"/>\n"
             "  <object name=\"b\"><model ids=\"ball\"/>"
             "<material slot=\"*\" ids=\"%s\">%s</material></object>\n"
             "  %s\n"
             "  <light name=\"sun\" type=\"sun\"><strength><fixed value=\"3\"/></strength></light>\n"
             "  <camera><elevation><fixed value=\"20\"/></elevation>"
             "<distance><fixed value=\"4\"/></distance><fov><fixed value=\"50\"/></fov></camera>\n"
             "</scenario>\n",
             env ? "64" : "8", material, extra ? extra : "", env ? env : "");
    return tu_scene_of(c, scen, 0);
}

/* Insert text after the first "<slot ...>" line's children start (before
 * "    </slot>"). */
static char *insert_before_slot_end(const char *xml, const char *text)
{
    const char *at = strstr(xml, "    </slot>");
    assert_non_null(at);
    size_t a = (size_t)(at - xml);
    char *r = malloc(strlen(xml) + strlen(text) + 1);
    memcpy(r, xml, a);
    strcpy(r + a, text);
    strcat(r, at);
    return r;
}

static void twin(ctx *c, int with_effects)
{
    char *pa = scene_of(c, "twin_param", NULL, NULL);
    char *ga = scene_of(c, "twin_graph", NULL, NULL);
    assert_non_null(strstr(ga, "<graph/>"));
    if (with_effects) {
        const char *fx = "      <effect type=\"dirt\" amount=\"0.7\" scale=\"0.3\" contrast=\"0.8\" "
                         "seed=\"5\"/>\n";
        char *p2 = insert_before_slot_end(pa, fx), *g2 = insert_before_slot_end(ga, fx);
        free(pa);
        free(ga);
        pa = p2;
        ga = g2;
    }
    sp_renderer *r1, *r2;
    sp_frame *f1 = tu_render(c, pa, 2, 0, &r1), *f2 = tu_render(c, ga, 2, 0, &r2);
    for (int p = 0; p < SP_PASS_COUNT; p++) {
        if (p == SP_PASS_MATERIAL)
            continue; /* the material ids differ */
        const float *a, *b;
        int ch;
        assert_int_equal(sp_frame_pass(f1, (sp_pass)p, &a, &ch), SP_OK);
        assert_int_equal(sp_frame_pass(f2, (sp_pass)p, &b, NULL), SP_OK);
        if (memcmp(a, b, (size_t)40 * 30 * (size_t)ch * sizeof(float)) != 0)
            fprintf(stderr, "pass %d differs\n", p);
        assert_memory_equal(a, b, (size_t)40 * 30 * (size_t)ch * sizeof(float));
    }
    /* and the image is not trivial: the ball covers pixels with colour */
    const float *a;
    assert_int_equal(sp_frame_pass(f1, SP_PASS_BEAUTY, &a, NULL), SP_OK);
    double sum = 0;
    for (int i = 0; i < 40 * 30; i++)
        sum += a[4 * i];
    assert_true(sum > 1.0);
    sp_frame_free(f1);
    sp_frame_free(f2);
    sp_renderer_free(r1);
    sp_renderer_free(r2);
    free(pa);
    free(ga);
}

static void test_principled_twin(void **state) { twin(*state, 0); }
static void test_principled_twin_effects(void **state) { twin(*state, 1); }

/* Mean beauty (RGB) over the pixels whose camera ray hits the ball near its
 * centre (the inner half of the disc). */
static void mean_inner(sp_frame *f, double out[3])
{
    const float *b, *inst;
    assert_int_equal(sp_frame_pass(f, SP_PASS_BEAUTY, &b, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL), SP_OK);
    double s[3] = {0, 0, 0};
    int n = 0;
    for (int y = 9; y < 21; y++)
        for (int x = 14; x < 26; x++) {
            int i = y * 40 + x;
            if (inst[i] != 1.0f)
                continue;
            for (int k = 0; k < 3; k++)
                s[k] += b[4 * i + k];
            n++;
        }
    assert_true(n > 50);
    for (int k = 0; k < 3; k++)
        out[k] = s[k] / n;
}

#define WHITE_WORLD "<environment ids=\"white\"/>"

/* The furnace: a convex Lambert object in a white world (radiance 1) with
 * the sun off shows its albedo; a Mix Shader of two diffuse closures with
 * factor 0.3 shows 0.7 a + 0.3 b. */
static void test_mix_furnace(void **state)
{
    ctx *c = *state;
    char *xml = scene_of(c, "mixed", NULL, WHITE_WORLD);
    /* the sun off: strength 0 */
    char *sun = strstr(xml, "strength=\"3\"");
    assert_non_null(sun);
    memcpy(sun, "strength=\"0\"", 12);
    sp_renderer *r;
    sp_frame *f = tu_render(c, xml, 2, 0, &r);
    double m[3];
    mean_inner(f, m);
    const double want[3] = {0.7 * 0.8 + 0.3 * 0.1, 0.7 * 0.1 + 0.3 * 0.6, 0.7 * 0.05 + 0.3 * 0.2};
    for (int k = 0; k < 3; k++) {
        if (fabs(m[k] - want[k]) > 0.01)
            fprintf(stderr, "channel %d: %g, want %g\n", k, m[k], want[k]);
        assert_true(fabs(m[k] - want[k]) < 0.01);
    }
    sp_frame_free(f);
    sp_renderer_free(r);
    free(xml);
}

/* The image of Mix(0.4) of a diffuse and a glossy closure is the weighted
 * sum of their images (expected values; within the noise of 64 spp). */
static void test_mix_weighted_sum(void **state)
{
    ctx *c = *state;
    const char *ids[3] = {"red", "glossy", "mixed_glossy"};
    double m[3][3];
    for (int i = 0; i < 3; i++) {
        char *xml = scene_of(c, ids[i], NULL, WHITE_WORLD);
        sp_renderer *r;
        sp_frame *f = tu_render(c, xml, 2, 0, &r);
        mean_inner(f, m[i]);
        sp_frame_free(f);
        sp_renderer_free(r);
        free(xml);
    }
    for (int k = 0; k < 3; k++) {
        double want = 0.6 * m[0][k] + 0.4 * m[1][k];
        if (fabs(m[2][k] - want) > 0.02 * (want + 0.1))
            fprintf(stderr, "channel %d: mix %g, weighted sum %g\n", k, m[2][k], want);
        assert_true(fabs(m[2][k] - want) < 0.02 * (want + 0.1));
    }
}

/* Emission: the camera sees colour x strength exactly; a palette in
 * override mode drives the exposed colour (scene <set>); a <set> in the
 * scene changes it. */
static void test_emission_palette_set(void **state)
{
    ctx *c = *state;
    char *xml = scene_of(c, "glow",
                         "<palette mode=\"override\"><color name=\"o\" rgb=\"0.9 0.5 0.1\"/></palette>",
                         NULL);
    assert_non_null(strstr(xml, "<set input=\"tint\" value=\"0.9 0.5 0.1 1\"/>"));
    sp_renderer *r;
    sp_frame *f = tu_render(c, xml, 2, 0, &r);
    const float *b, *inst;
    assert_int_equal(sp_frame_pass(f, SP_PASS_BEAUTY, &b, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL), SP_OK);
    int n = 0;
    for (int i = 0; i < 40 * 30; i++) {
        if (inst[i] != 1.0f || b[4 * i + 3] != 1.0f)
            continue; /* the whole pixel on the ball */
        assert_true(fabsf(b[4 * i] - 0.9f * 2.5f) < 1e-5f);
        assert_true(fabsf(b[4 * i + 1] - 0.5f * 2.5f) < 1e-5f);
        assert_true(fabsf(b[4 * i + 2] - 0.1f * 2.5f) < 1e-5f);
        n++;
    }
    assert_true(n > 100);
    sp_frame_free(f);
    sp_renderer_free(r);
    /* a set naming no exposed input is an error naming the line */
    char *bad = strstr(xml, "input=\"tint\"");
    memcpy(bad, "input=\"tins\"", 12);
    assert_int_equal(sp_renderer_new(c->db, NULL, &r), SP_OK);
    sp_diagnostics_clear(c->diag);
    assert_int_equal(sp_frame_load_memory(r, xml, strlen(xml), "scene.xml", c->diag, &f),
                     SP_ERROR_INVALID_INPUT);
    assert_non_null(strstr(sp_diagnostics_message(c->diag, 0),
                           "<set input=\"tins\">: material 'glow' has no exposed input 'tins'"));
    sp_renderer_free(r);
    free(xml);
}

/* A scenario binds an exposed input: OBJECT.material.SLOT.input.NAME is a
 * parameter of its own, written into the scene as the slot's <set>. */
static void test_scenario_input(void **state)
{
    ctx *c = *state;
    char *xml = scene_of(c, "glow", "<input name=\"power\"><uniform min=\"3\" max=\"5\"/></input>",
                         NULL);
    const char *pv = strstr(xml, "<param name=\"b.material.*.input.power\"");
    assert_non_null(pv);
    const char *val = strstr(pv, " value=\"");
    assert_non_null(val);
    double v = strtod(val + 8, NULL);
    assert_true(v >= 3 && v <= 5);
    char want[128];
    snprintf(want, sizeof want, "<set input=\"power\" value=\"%.9g\"/>", (double)(float)v);
    const char *set = strstr(xml, "<set input=\"power\" value=\"");
    assert_non_null(set);
    float sv = strtof(set + strlen("<set input=\"power\" value=\""), NULL);
    assert_true(sv == (float)v);
    sp_renderer *r;
    sp_frame *f = tu_render(c, xml, 2, 0, &r);
    const float *b, *inst;
    assert_int_equal(sp_frame_pass(f, SP_PASS_BEAUTY, &b, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL), SP_OK);
    int n = 0;
    for (int i = 0; i < 40 * 30; i++)
        if (inst[i] == 1.0f && b[4 * i + 3] == 1.0f) {
            assert_true(fabsf(b[4 * i + 2] - 0.8f * sv) < 1e-5f);
            n++;
        }
    assert_true(n > 100);
    (void)want;
    sp_frame_free(f);
    sp_renderer_free(r);
    free(xml);
}

/* Holdout: where the ball is, the alpha is 0. */
static void test_holdout(void **state)
{
    ctx *c = *state;
    char *xml = scene_of(c, "hold", NULL, WHITE_WORLD);
    sp_renderer *r;
    sp_frame *f = tu_render(c, xml, 2, 0, &r);
    const float *b, *inst;
    assert_int_equal(sp_frame_pass(f, SP_PASS_BEAUTY, &b, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL), SP_OK);
    int n = 0;
    for (int i = 0; i < 40 * 30; i++)
        if (inst[i] == 1.0f && i % 40 > 12 && i % 40 < 28 && i / 40 > 8 && i / 40 < 22) {
            assert_true(b[4 * i + 3] == 0.0f);
            assert_true(b[4 * i] == 0.0f);
            n++;
        }
    assert_true(n > 50);
    sp_frame_free(f);
    sp_renderer_free(r);
    free(xml);
}

/* Transparent white in a white world: every camera path passes the ball
 * and sees the world, 1 exactly.  Sharp white glass: no energy lost (a
 * sphere has no total internal reflection), 1 on average. */
static void test_transparent_and_glass_furnace(void **state)
{
    ctx *c = *state;
    const char *ids[2] = {"clear", "glass"};
    for (int k = 0; k < 2; k++) {
        char *xml = scene_of(c, ids[k], NULL, WHITE_WORLD);
        char *sun = strstr(xml, "strength=\"3\"");
        assert_non_null(sun);
        memcpy(sun, "strength=\"0\"", 12);
        sp_renderer *r;
        sp_frame *f = tu_render(c, xml, 2, 0, &r);
        double m[3];
        mean_inner(f, m);
        for (int ch = 0; ch < 3; ch++) {
            if (fabs(m[ch] - 1.0) > (k ? 0.02 : 1e-5))
                fprintf(stderr, "%s channel %d: %g, want 1\n", ids[k], ch, m[ch]);
            assert_true(fabs(m[ch] - 1.0) < (k ? 0.02 : 1e-5));
        }
        sp_frame_free(f);
        sp_renderer_free(r);
        free(xml);
    }
}

/* Light Path: an emission whose strength is Is Camera Ray shows its colour
 * to the camera, exactly. */
static void test_light_path_camera(void **state)
{
    ctx *c = *state;
    char *xml = scene_of(c, "camera_only", NULL, NULL);
    sp_renderer *r;
    sp_frame *f = tu_render(c, xml, 2, 0, &r);
    const float *b, *inst;
    assert_int_equal(sp_frame_pass(f, SP_PASS_BEAUTY, &b, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL), SP_OK);
    int n = 0;
    for (int i = 0; i < 40 * 30; i++)
        if (inst[i] == 1.0f && b[4 * i + 3] == 1.0f) {
            assert_true(b[4 * i] == 1.0f && b[4 * i + 1] == 0.5f && b[4 * i + 2] == 0.25f);
            n++;
        }
    assert_true(n > 100);
    sp_frame_free(f);
    sp_renderer_free(r);
    free(xml);
}

/* --- Object Info Random -------------------------------------------------------- */

/* Sample `index` of a scenario whose objects are `objects` (with the
 * scenario's usual light and camera); the scene document (owned). */
static char *sample_of(ctx *c, const char *objects, uint64_t index)
{
    char scen[4096];
    snprintf(scen, sizeof scen,
             "<?xml version=\"1.0\"?>\n<scenario format=\"1\" name=\"t\">\n"
             "  <sampling samples=\"8\"/>\n"
             "  <image width=\"40\" height=\"30\" spp=\"8\"/>\n"
             "%s"
             "  <light name=\"sun\" type=\"sun\"><strength><fixed value=\"3\"/></strength></light>\n"
             "  <camera><elevation><fixed value=\"20\"/></elevation>"
             "<distance><fixed value=\"4\"/></distance><fov><fixed value=\"50\"/></fov></camera>\n"
             "</scenario>\n",
             objects);
    return tu_scene_of(c, scen, index);
}

/* The random attribute of the k-th <object> of a scene document, checked
 * against the scene reader's accessor. */
static double random_of(ctx *c, const char *xml, size_t k)
{
    const char *at = xml;
    for (size_t i = 0; i <= k; i++) {
        at = strstr(at, "  <object ");
        assert_non_null(at);
        at++;
    }
    const char *end = strchr(at, '>');
    const char *ra = strstr(at, " random=\"");
    assert_non_null(ra);
    assert_true(ra < end);
    double v = strtod(ra + 9, NULL);
    sp_scene_desc *d = NULL;
    sp_diagnostics_clear(c->diag);
    if (sp_scene_desc_read_memory(xml, strlen(xml), "scene.xml", c->diag, &d) != SP_OK) {
        sp_diagnostics_print(c->diag, stderr);
        fail();
    }
    const sp_scene_object_info *oi = sp_scene_desc_object(d, k);
    assert_non_null(oi);
    assert_int_equal(oi->random_written, 1);
    assert_true(oi->random == v);
    sp_scene_desc_free(d);
    return v;
}

#define TWO_BALLS(extra_a)                                                                   \
    "  <object name=\"a\"><model ids=\"ball\"/><material slot=\"*\" ids=\"rnd\"/>" extra_a \
    "</object>\n"                                                                           \
    "  <object name=\"b\"><model ids=\"ball\"/><material slot=\"*\" ids=\"rnd\"/>"         \
    "<x><fixed value=\"3\"/></x></object>\n"

/* Undeclared: a pure function of the sample and the object, in [0, 1), and
 * no coordinate is bound for it. */
static void test_object_random_hash(void **state)
{
    ctx *c = *state;
    double v[8][2];
    for (uint64_t i = 0; i < 8; i++) {
        char *x1 = sample_of(c, TWO_BALLS(""), i), *x2 = sample_of(c, TWO_BALLS(""), i);
        assert_string_equal(x1, x2); /* same sample, same scene */
        assert_null(strstr(x1, "name=\"a.random\""));
        for (size_t k = 0; k < 2; k++) {
            v[i][k] = random_of(c, x1, k);
            assert_true(v[i][k] >= 0.0 && v[i][k] < 1.0);
            /* a multiple of 2^-24, exact as a float */
            assert_true(ldexp(v[i][k], 24) == floor(ldexp(v[i][k], 24)));
        }
        assert_true(v[i][0] != v[i][1]); /* different objects */
        free(x1);
        free(x2);
    }
    for (int i = 0; i < 8; i++)
        for (int j = 0; j < i; j++)
            assert_true(v[i][0] != v[j][0] && v[i][1] != v[j][1]); /* different samples */
    /* the hash itself: sample 3, object 1 (instance 2), as documented in
     * docs/format-scenario.md, recomputed here from its definition */
    uint64_t key = ((uint64_t)3 << 32) | 2u;
    uint64_t h = sp__hash64(sp__hash64(key) ^ 0x4f424a52414e44ull);
    assert_true(v[3][1] == (double)(h >> 40) * 0x1p-24);
}

/* Declared <random>: OBJECT.random binds a coordinate like <yaw>, and the
 * object's value is the drawn value's fractional part. */
static void test_object_random_param(void **state)
{
    ctx *c = *state;
    char *x = sample_of(c, TWO_BALLS("<random coord=\"5\"><uniform min=\"0\" max=\"1\"/></random>"), 2);
    const char *p = strstr(x, "<param name=\"a.random\"");
    assert_non_null(p);
    assert_non_null(strstr(p, " coord=\"5\""));
    const char *u = strstr(p, " u=\""), *val = strstr(p, " value=\"");
    assert_non_null(u);
    assert_non_null(val);
    double uv = strtod(u + 4, NULL), vv = strtod(val + 8, NULL);
    assert_true(uv == vv);
    assert_true(random_of(c, x, 0) == vv);
    free(x);
    x = sample_of(c, TWO_BALLS("<random><fixed value=\"2.25\"/></random>"), 0);
    assert_true(random_of(c, x, 0) == 0.25);
    free(x);
    x = sample_of(c, TWO_BALLS("<random><fixed value=\"-0.25\"/></random>"), 0);
    assert_true(random_of(c, x, 0) == 0.75);
    free(x);
}

/* Replace the value of the first random="..." (the first object's). */
static char *with_random(const char *xml, const char *value)
{
    const char *ra = strstr(xml, " random=\"");
    assert_non_null(ra);
    const char *q = strchr(ra + 9, '"');
    size_t a = (size_t)(ra - xml);
    char *r = malloc(strlen(xml) + (value ? strlen(value) : 0) + 16);
    memcpy(r, xml, a);
    if (value)
        sprintf(r + a, " random=\"%s\"%s", value, q + 1);
    else
        strcpy(r + a, q + 1);
    return r;
}

/* The mean beauty red of the pixels fully on instance 1 (the first ball),
 * and the beauty pass copied (owned) into *beauty. */
static double render_random(ctx *c, const char *xml, float **beauty)
{
    sp_renderer *r;
    sp_frame *f = tu_render(c, xml, 2, 0, &r);
    const float *b, *inst;
    assert_int_equal(sp_frame_pass(f, SP_PASS_BEAUTY, &b, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL), SP_OK);
    double sum = 0;
    int n = 0;
    for (int i = 0; i < 40 * 30; i++)
        if (inst[i] == 1.0f && b[4 * i + 3] == 1.0f) {
            /* Emission of colour (Random, Random, Random) */
            assert_true(fabsf(b[4 * i] - b[4 * i + 1]) < 1e-6f);
            assert_true(fabsf(b[4 * i] - b[4 * i + 2]) < 1e-6f);
            sum += b[4 * i];
            n++;
        }
    assert_true(n > 100);
    *beauty = malloc(sizeof(float) * 4 * 40 * 30);
    memcpy(*beauty, b, sizeof(float) * 4 * 40 * 30);
    sp_frame_free(f);
    sp_renderer_free(r);
    return sum / n;
}

/* The renderer's Object Info Random is the scene's value: two values render
 * differently (each exactly its value), the same value identically; a scene
 * without the attribute takes Cycles' value for the object's name. */
static void test_object_random_render(void **state)
{
    ctx *c = *state;
    char *x = sample_of(c, "  <object name=\"a\"><model ids=\"ball\"/>"
                           "<material slot=\"*\" ids=\"rnd\"/></object>\n", 0);
    char *x25 = with_random(x, "0.25"), *x75 = with_random(x, "0.75");
    char *x25b = with_random(x, "0.25"), *old = with_random(x, NULL);
    float *b25, *b75, *b25b, *bold;
    assert_true(fabs(render_random(c, x25, &b25) - 0.25) < 1e-6);
    assert_true(fabs(render_random(c, x75, &b75) - 0.75) < 1e-6);
    render_random(c, x25b, &b25b);
    assert_memory_equal(b25, b25b, sizeof(float) * 4 * 40 * 30);
    assert_memory_not_equal(b25, b75, sizeof(float) * 4 * 40 * 30);
    /* an old scene: no attribute; the accessor says so and gives the default */
    double want = sp__svm_object_random("a");
    assert_true(fabs(render_random(c, old, &bold) - want) < 1e-6);
    sp_scene_desc *d = NULL;
    assert_int_equal(sp_scene_desc_read_memory(old, strlen(old), "scene.xml", c->diag, &d), SP_OK);
    assert_int_equal(sp_scene_desc_object(d, 0)->random_written, 0);
    assert_true(sp_scene_desc_object(d, 0)->random == (double)want);
    sp_scene_desc_free(d);
    free(b25);
    free(b75);
    free(b25b);
    free(bold);
    free(x25);
    free(x75);
    free(x25b);
    free(old);
    free(x);
}

/* Geometry Pointiness and Random Per Island reach the VM: an Emission of
 * (Pointiness, Random Per Island, 0) on the sphere primitive shows, at every
 * pixel, a pointiness within the range of the mesh's vertex values (above
 * 0.5: the sphere is convex everywhere) and the one island's value
 * (sp__mesh_topology, tested against Blender by topology_blender). */
static void test_topology_render(void **state)
{
    ctx *c = *state;
    char *x = sample_of(c, "  <object name=\"a\"><model ids=\"ball\"/>"
                           "<material slot=\"*\" ids=\"topo\"/></object>\n", 0);
    sp__mesh m;
    assert_int_equal(sp__mesh_primitive(SP_PRIMITIVE_SPHERE, 2.0f, &m), SP_OK);
    assert_int_equal(sp__mesh_topology(&m), SP_OK);
    float lo = 1, hi = 0;
    for (uint32_t v = 0; v < m.vertex_count; v++) {
        lo = fminf(lo, m.pointiness[v]);
        hi = fmaxf(hi, m.pointiness[v]);
    }
    for (uint32_t t = 1; t < m.triangle_count; t++)
        assert_true(m.island_random[t] == m.island_random[0]); /* one island */
    assert_true(lo > 0.5f && hi < 0.6f);
    sp_renderer *r;
    sp_frame *f = tu_render(c, x, 2, 0, &r);
    const float *b, *inst;
    assert_int_equal(sp_frame_pass(f, SP_PASS_BEAUTY, &b, NULL), SP_OK);
    assert_int_equal(sp_frame_pass(f, SP_PASS_INSTANCE, &inst, NULL), SP_OK);
    int n = 0;
    for (int i = 0; i < 40 * 30; i++)
        if (inst[i] == 1.0f && b[4 * i + 3] == 1.0f) {
            assert_true(b[4 * i] >= lo - 1e-6f && b[4 * i] <= hi + 1e-6f);
            assert_true(fabsf(b[4 * i + 1] - m.island_random[0]) < 1e-6f);
            assert_true(b[4 * i + 2] == 0.0f);
            n++;
        }
    assert_true(n > 100);
    sp_frame_free(f);
    sp_renderer_free(r);
    sp__mesh_free(&m);
    free(x);
}

/* Load (not render) a scene document on r; the frame. */
static sp_frame *load_on(ctx *c, sp_renderer *r, const char *xml)
{
    sp_frame *f = NULL;
    sp_diagnostics_clear(c->diag);
    if (sp_frame_load_memory(r, xml, strlen(xml), "scene.xml", c->diag, &f) != SP_OK) {
        sp_diagnostics_print(c->diag, stderr);
        fail();
    }
    return f;
}

/* The topology arrays count in the model's cache entry: a sheet of 28 800
 * triangles with a material that reads Pointiness holds 4 bytes per vertex
 * and per triangle more than with one that does not, and the budget
 * honours them.  Frames: the sheet (plain), then a cube, then the sheet
 * with the topology material.  With a budget between the sheet and the
 * cube with and without the topology (half the topology's bytes of margin
 * either way: Embree's memory for a BVH varies by some kilobytes from one
 * renderer to the next), the third frame's growth evicts the unpinned
 * cube. */
static void test_topology_cache_bytes(void **state)
{
    ctx *c = *state;
    char *xs = sample_of(c, "  <object name=\"a\"><model ids=\"sheet\"/>"
                            "<material slot=\"*\" ids=\"red\"/></object>\n", 0);
    char *xb = sample_of(c, "  <object name=\"a\"><model ids=\"box\"/>"
                            "<material slot=\"*\" ids=\"red\"/></object>\n", 0);
    char *xt = sample_of(c, "  <object name=\"a\"><model ids=\"sheet\"/>"
                            "<material slot=\"*\" ids=\"topo\"/></object>\n", 0);
    const uint64_t nv = (SHEET_N + 1) * (SHEET_N + 1), nt = 2 * SHEET_N * SHEET_N;
    const uint64_t topo = 4 * (nv + nt);
    const char *xml[3] = {xs, xb, xt};
    uint64_t held[3];
    sp_cache_stats cs;
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    opt.threads = 1;
    sp_renderer *r;
    assert_int_equal(sp_renderer_new(c->db, &opt, &r), SP_OK);
    for (int i = 0; i < 3; i++) {
        sp_frame *f = load_on(c, r, xml[i]);
        sp_renderer_cache_stats(r, &cs);
        held[i] = cs.bytes_held;
        sp_frame_free(f);
    }
    assert_int_equal(cs.evictions, 0);
    assert_int_equal(cs.loads, 2);
    assert_int_equal(cs.hits, 1);              /* the sheet, in the third frame */
    assert_true(held[1] > held[0]);            /* the cube */
    assert_int_equal(held[2] - held[1], topo); /* the sheet's topology */
    /* Once computed, the topology stays: a fourth frame adds nothing. */
    sp_frame *f = load_on(c, r, xt);
    sp_renderer_cache_stats(r, &cs);
    assert_int_equal(cs.bytes_held, held[2]);
    sp_frame_free(f);
    sp_renderer_free(r);

    opt.cache_bytes = held[1] + topo / 2;
    assert_int_equal(sp_renderer_new(c->db, &opt, &r), SP_OK);
    uint64_t h[2];
    for (int i = 0; i < 2; i++) {
        sp_frame_free(load_on(c, r, xml[i]));
        sp_renderer_cache_stats(r, &cs);
        h[i] = cs.bytes_held;
    }
    assert_int_equal(cs.evictions, 0);
    assert_true(h[1] <= opt.cache_bytes);
    f = load_on(c, r, xt);
    sp_renderer_cache_stats(r, &cs);
    assert_int_equal(cs.evictions, 1);         /* the cube */
    assert_int_equal(cs.bytes_held, h[0] + topo);
    assert_int_equal(sp_frame_render(f, 0, NULL, NULL), SP_OK); /* still renders */
    sp_frame_free(f);
    /* The cube comes back: a load, and now the sheet (unpinned) goes. */
    f = load_on(c, r, xb);
    sp_renderer_cache_stats(r, &cs);
    assert_int_equal(cs.loads, 3);
    assert_int_equal(cs.evictions, 2);
    assert_true(cs.bytes_held > 0 && cs.bytes_held < h[0]); /* the cube alone */
    sp_frame_free(f);
    sp_renderer_free(r);
    free(xs);
    free(xb);
    free(xt);
}

/* The UV map's tangents are computed only for models a material reads them
 * on: a tangent-space Normal Map (graph), a Tangent node on the UV map
 * (alone or as an anisotropic closure's tangent), a parameter material's
 * normal map; not for a plain graph, an anisotropic closure on its default
 * (radial) tangent, a radial Tangent node, an object-space Normal Map, a
 * Normal Map whose output goes nowhere, a normal texture of strength 0.
 * Each on a fresh renderer with the 28 800-triangle sheet: the model has
 * tangents or none, and its cache entry is 48 bytes per triangle larger
 * with them.  A frame whose material reads no tangents renders the same
 * bytes with or without them on its (shared) model. */
static void test_tangents_only_where_read(void **state)
{
    ctx *c = *state;
    static const struct { const char *id; int reads; } cases[] = {
        {"red", 0}, {"glossy", 0}, {"aniso", 0}, {"tanradial", 0}, {"nm_object", 0},
        {"nm_unused", 0}, {"param_flat", 0}, {"twin_graph", 1}, {"tanuv", 1},
        {"aniso_uv", 1}, {"twin_param", 1},
    };
    const uint64_t nt = 2 * SHEET_N * SHEET_N;
    uint64_t plain = 0;
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        char obj[256];
        snprintf(obj, sizeof obj, "  <object name=\"a\"><model ids=\"sheet\"/>"
                                  "<material slot=\"*\" ids=\"%s\"/></object>\n", cases[i].id);
        char *x = sample_of(c, obj, 0);
        sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
        opt.threads = 1;
        sp_renderer *r;
        assert_int_equal(sp_renderer_new(c->db, &opt, &r), SP_OK);
        sp_frame *f = load_on(c, r, x);
        const sp__mesh *m = &f->objects[0].model->mesh;
        sp_cache_stats cs;
        sp_renderer_cache_stats(r, &cs);
        printf("%-10s: tangents %s, model and textures %llu bytes\n", cases[i].id,
               m->tangents ? "computed" : "none", (unsigned long long)cs.bytes_held);
        if (cases[i].reads != (m->tangents != NULL))
            fail_msg("material '%s': tangents %s", cases[i].id,
                     m->tangents ? "computed, but nothing reads them" : "missing");
        if (!strcmp(cases[i].id, "red"))
            plain = cs.bytes_held;
        if (!strcmp(cases[i].id, "tanuv") || !strcmp(cases[i].id, "glossy"))
            /* the same model, textures and programs aside (neither has a texture) */
            assert_int_equal(cs.bytes_held - plain, cases[i].reads ? 48 * nt : 0);
        sp_frame_free(f);
        sp_renderer_free(r);
        free(x);
    }
    /* the ground's plane: tangents with a normal-mapped (parameter)
     * material, none with a plain one */
    for (int k = 0; k < 2; k++) {
        char obj[512];
        snprintf(obj, sizeof obj, "  <ground mode=\"surface\" size=\"6\"><material ids=\"%s\"/>"
                                  "</ground>\n  <object name=\"a\"><model ids=\"box\"/>"
                                  "<material slot=\"*\" ids=\"red\"/></object>\n",
                 k ? "twin_param" : "param_flat");
        char *x = sample_of(c, obj, 0);
        sp_renderer *r = tu_renderer(c->db, 1);
        sp_frame *f = load_on(c, r, x);
        assert_true(f->ground_mode == SP__GROUND_SURFACE);
        printf("ground with %s: tangents %s\n", k ? "twin_param" : "param_flat",
               f->ground_model.mesh.tangents ? "computed" : "none");
        assert_true((f->ground_model.mesh.tangents != NULL) == (k == 1));
        sp_frame_free(f);
        sp_renderer_free(r);
        free(x);
    }
    /* a plain frame, alone and after a frame that computed the shared
     * model's tangents: the same picture */
    char *xp = sample_of(c, "  <object name=\"a\"><model ids=\"sheet\"/>"
                            "<material slot=\"*\" ids=\"glossy\"/></object>\n", 0);
    char *xt = sample_of(c, "  <object name=\"a\"><model ids=\"sheet\"/>"
                            "<material slot=\"*\" ids=\"tanuv\"/></object>\n", 0);
    float *img[2];
    size_t bytes = 0;
    for (int k = 0; k < 2; k++) {
        sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
        opt.threads = 2;
        sp_renderer *r;
        assert_int_equal(sp_renderer_new(c->db, &opt, &r), SP_OK);
        if (k == 1)
            sp_frame_free(load_on(c, r, xt));
        sp_frame *f = load_on(c, r, xp);
        assert_true((f->objects[0].model->mesh.tangents != NULL) == (k == 1));
        assert_int_equal(sp_frame_render(f, 0, NULL, NULL), SP_OK);
        bytes = (size_t)f->width * f->height * 4 * sizeof(float);
        img[k] = malloc(bytes);
        assert_non_null(img[k]);
        memcpy(img[k], f->beauty, bytes);
        sp_frame_free(f);
        sp_renderer_free(r);
    }
    assert_memory_equal(img[0], img[1], bytes);
    free(img[0]);
    free(img[1]);
    free(xp);
    free(xt);
}

/* Cycles' Object Info Random of a named object (the default of a scene
 * without the attribute): hash_uint2(hash_string(name), 0) / 0xFFFFFFFF with
 * hash_string h = 37 h + c (checked against Blender in geom_nodes_blender). */
static void test_object_random_values(void **state)
{
    (void)state;
    uint32_t hs = 0;
    for (const char *s = "Cube"; *s; s++)
        hs = hs * 37u + (unsigned char)*s;
    assert_int_equal(hs, ((67u * 37u + 117u) * 37u + 98u) * 37u + 101u);
    float r = sp__svm_object_random("Cube");
    assert_true(r >= 0.0f && r <= 1.0f);
    assert_true(r == sp__hash_uint2_to_float(hs, 0));
    assert_true(sp__svm_object_random("Cube") != sp__svm_object_random("Cube.001"));
}

/* A value outside [0, 1) is refused with the line of its <object>. */
static void test_object_random_bad(void **state)
{
    ctx *c = *state;
    char *x = sample_of(c, TWO_BALLS(""), 0);
    const char *bad[] = {"1", "-0.5", "1.5", "abc"};
    const char *at = strstr(x, "  <object ");
    int line = 1;
    for (const char *s = x; s < at; s++)
        line += *s == '\n';
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        char *y = with_random(x, bad[i]);
        sp_scene_desc *d = NULL;
        sp_diagnostics_clear(c->diag);
        assert_int_equal(sp_scene_desc_read_memory(y, strlen(y), "scene.xml", c->diag, &d),
                         SP_ERROR_INVALID_INPUT);
        assert_null(d);
        assert_true(sp_diagnostics_count(c->diag) >= 1);
        assert_string_equal(sp_diagnostics_file(c->diag, 0), "scene.xml");
        assert_int_equal(sp_diagnostics_line(c->diag, 0), line);
        assert_non_null(strstr(sp_diagnostics_message(c->diag, 0), "random"));
        free(y);
    }
    free(x);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_folding_and_used_nodes),
        cmocka_unit_test(test_vm_per_point),
        cmocka_unit_test(test_mix_weights_and_exposed),
        cmocka_unit_test(test_bump_analytic),
        cmocka_unit_test(test_displacement_as_bump),
        cmocka_unit_test_setup_teardown(test_principled_twin, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_principled_twin_effects, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_mix_furnace, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_mix_weighted_sum, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_emission_palette_set, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_holdout, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_scenario_input, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_transparent_and_glass_furnace, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_light_path_camera, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_object_random_hash, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_object_random_param, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_object_random_render, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_topology_render, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_topology_cache_bytes, setup, tu_ctx_close),
        cmocka_unit_test_setup_teardown(test_tangents_only_where_read, setup, tu_ctx_close),
        cmocka_unit_test(test_object_random_values),
        cmocka_unit_test_setup_teardown(test_object_random_bad, setup, tu_ctx_close),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
