/*
 * test_graph.c - shader-graph materials in the database
 * (native/src/dataset/graph.c, graph_nodes.c; docs/format-graph.md): the
 * node registry, a valid graph read into plain structs, and one material
 * per kind of mistake with its exact file:line message; <dropped> warnings.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "dataset/graph.h"
#include "synthpipe/database.h"
#include "testutil.h"

/* A database folder with one material file holding `body` (inside
 * <material>); returns the folder (owned). */
static char *make_db(const char *body)
{
    char *dir = tu_mkdtemp();
    assert_non_null(dir);
    char path[512];
    snprintf(path, sizeof path, "%s/database.xml", dir);
    assert_int_equal(tu_write(path, "<database format=\"1\" name=\"t\">"
                                    "<class name=\"thing\" id=\"1\"/></database>\n"), 0);
    snprintf(path, sizeof path, "%s/materials", dir);
    assert_int_equal(mkdir(path, 0777), 0);
    snprintf(path, sizeof path, "%s/textures", dir);
    assert_int_equal(mkdir(path, 0777), 0);
    snprintf(path, sizeof path, "%s/textures/a.png", dir);
    assert_int_equal(tu_write(path, "not really a png"), 0);
    snprintf(path, sizeof path, "%s/materials/m.xml", dir);
    char *text = malloc(strlen(body) + 256);
    assert_non_null(text);
    sprintf(text, "<material id=\"m\" kind=\"universal\" tags=\"x\">\n%s</material>\n", body);
    assert_int_equal(tu_write(path, text), 0);
    free(text);
    return dir;
}

/* Opens the database of `body`: expects failure with exactly one
 * diagnostic "materials/m.xml:LINE: MESSAGE". */
static void expect_error(const char *body, int line, const char *message)
{
    char *dir = make_db(body);
    sp_diagnostics *d = NULL;
    assert_int_equal(sp_diagnostics_new(&d), SP_OK);
    sp_database *db = NULL;
    sp_status st = sp_database_open(dir, d, &db);
    if (sp_diagnostics_count(d) != 1 || st != SP_ERROR_INVALID_INPUT)
        sp_diagnostics_print(d, stderr);
    assert_int_equal(st, SP_ERROR_INVALID_INPUT);
    assert_null(db);
    assert_int_equal(sp_diagnostics_count(d), 1);
    const char *file = sp_diagnostics_file(d, 0);
    assert_non_null(strstr(file, "materials/m.xml"));
    if (strcmp(sp_diagnostics_message(d, 0), message) != 0 || sp_diagnostics_line(d, 0) != line)
        fprintf(stderr, "got   %d: %s\nwant  %d: %s\n", sp_diagnostics_line(d, 0),
                sp_diagnostics_message(d, 0), line, message);
    assert_int_equal(sp_diagnostics_line(d, 0), line);
    assert_string_equal(sp_diagnostics_message(d, 0), message);
    sp_diagnostics_free(d);
    tu_rmtree(dir);
    free(dir);
}

static void test_registry(void **state)
{
    (void)state;
    assert_true(sp__graph_node_count() >= 65);
    for (int i = 1; i < sp__graph_node_count(); i++) /* sorted for bsearch */
        assert_true(strcmp(sp__graph_node_at(i - 1)->type, sp__graph_node_at(i)->type) < 0);
    const sp__node_def *d = sp__graph_node_find("BsdfPrincipled");
    assert_non_null(d);
    int k = sp__graph_node_input(d, "Base Color");
    assert_true(k >= 0);
    assert_int_equal(d->inputs[k].type, SP__SOCK_COLOR);
    assert_true(d->inputs[k].def[0] > 0.79f && d->inputs[k].def[0] < 0.81f);
    assert_int_equal(d->outputs[0].type, SP__SOCK_SHADER);
    assert_true(d->flags & SP__NODE_CLOSURE);
    const sp__node_def *mix = sp__graph_node_find("Mix");
    assert_true(sp__graph_node_input(mix, "A_Color") >= 0);
    assert_true(sp__graph_node_output(mix, "Result_Vector") >= 0);
    const sp__node_def *math = sp__graph_node_find("Math");
    int op = sp__graph_node_prop(math, "operation");
    assert_true(op >= 0);
    assert_int_equal(sp__graph_prop_check(&math->props[op], "MULTIPLY"), 0);
    assert_int_equal(sp__graph_prop_check(&math->props[op], "multiply"), -1);
    assert_true(sp__graph_node_input(math, "Value_001") >= 0);
    assert_null(sp__graph_node_find("VolumeScatter"));
    static const char *const required[] = {
        "BsdfPrincipled", "BsdfDiffuse", "BsdfGlossy", "BsdfAnisotropic", "BsdfGlass",
        "BsdfRefraction", "BsdfTransparent", "BsdfTranslucent", "Emission", "BsdfVelvet",
        "SubsurfaceScattering", "Holdout", "MixShader", "AddShader", "TexCoord", "NewGeometry",
        "LayerWeight", "Fresnel", "LightPath", "Value", "RGB", "Attribute", "Tangent",
        "ObjectInfo", "UVMap", "TexImage", "TexNoise", "TexVoronoi", "TexMusgrave", "TexWave",
        "TexMagic", "TexBrick", "TexChecker", "TexGradient", "TexWhiteNoise", "Math",
        "VectorMath", "MixRGB", "Mix", "ValToRGB", "RGBCurve", "MapRange", "Clamp",
        "SeparateRGB", "CombineRGB", "SeparateHSV", "CombineHSV", "SeparateXYZ", "CombineXYZ",
        "HueSaturation", "BrightContrast", "Gamma", "Invert", "RGBToBW", "Blackbody",
        "Wavelength", "Mapping", "Bump", "NormalMap", "Displacement", "VectorTransform"};
    for (size_t i = 0; i < sizeof required / sizeof *required; i++)
        assert_non_null(sp__graph_node_find(required[i]));
}

static const char *const good =
    "<graph format=\"1\">\n"                                                   /* 2 */
    "  <node id=\"n0\" type=\"TexCoord\" label=\"Texture Coordinate\"/>\n"      /* 3 */
    "  <node id=\"n1\" type=\"TexImage\">\n"                                    /* 4 */
    "    <prop name=\"interpolation\" value=\"Linear\"/>\n"
    "    <image file=\"textures/a.png\" colorspace=\"non-color\"/>\n"
    "  </node>\n"
    "  <node id=\"n2\" type=\"ValToRGB\">\n"
    "    <ramp interpolation=\"EASE\"><stop position=\"0\" color=\"0 0 0 1\"/>"
    "<stop position=\"1\" color=\"1 1 1 1\"/></ramp>\n"
    "  </node>\n"
    "  <node id=\"n3\" type=\"BsdfPrincipled\">\n"
    "    <prop name=\"distribution\" value=\"GGX\"/>\n"
    "    <input name=\"Roughness\" value=\"0.25\"/>\n"
    "    <input name=\"Emission\" value=\"1 0.5 0 1\"/>\n"
    "  </node>\n"
    "  <node id=\"n4\" type=\"RGB\"><output name=\"Color\" value=\"0.1 0.2 0.3 1\"/></node>\n"
    "  <link from=\"n0.UV\" to=\"n1.Vector\"/>\n"
    "  <link from=\"n1.Color\" to=\"n2.Fac\"/>\n"
    "  <link from=\"n2.Color\" to=\"n3.Subsurface Color\"/>\n"
    "  <link from=\"n4.Color\" to=\"n3.Emission\"/>\n"
    "  <output surface=\"n3.BSDF\"/>\n"
    "  <expose name=\"tint\" node=\"n4\" socket=\"Color\" type=\"color\" palette=\"1\"/>\n"
    "  <expose name=\"rough\" node=\"n3\" socket=\"Roughness\" type=\"float\" min=\"0\" max=\"1\"/>\n"
    "  <dropped node=\"Volume Scatter\" type=\"VolumeScatter\" reason=\"volume shaders are not rendered\"/>\n"
    "</graph>\n"
    "<effects accept=\"dirt\"/>\n";

static void test_valid_graph(void **state)
{
    (void)state;
    char *dir = make_db(good);
    sp_database *db = tu_open_db(dir);
    const sp_material_info *m = sp_database_material(db, 0);
    assert_non_null(m->graph);
    assert_int_equal(m->has_effects, 1);
    const sp__graph *g = m->graph;
    assert_int_equal(g->node_count, 5);
    assert_int_equal(g->link_count, 4);
    assert_string_equal(g->nodes[0].label, "Texture Coordinate");
    assert_int_equal(g->nodes[1].image->colorspace, SP__GRAPH_CS_NONCOLOR);
    assert_string_equal(g->nodes[1].image->file, "textures/a.png");
    assert_int_equal(g->nodes[2].ramp->stop_count, 2);
    assert_string_equal(g->nodes[2].ramp->interpolation, "EASE");
    assert_int_equal(g->surface_node, 3);
    float v[4];
    sp__graph_input_value(g, 3, sp__graph_node_input(g->nodes[3].def, "Roughness"), v);
    assert_true(v[0] == 0.25f);
    sp__graph_input_value(g, 3, sp__graph_node_input(g->nodes[3].def, "Metallic"), v);
    assert_true(v[0] == 0.0f); /* the registry's default */
    assert_int_equal(sp_graph_expose_count(m->graph), 2);
    sp_graph_expose_info x;
    assert_int_equal(sp_graph_expose(m->graph, 0, &x), SP_OK);
    assert_string_equal(x.name, "tint");
    assert_int_equal(x.type, SP_GRAPH_COLOR);
    assert_int_equal(x.palette, 1);
    assert_true(x.value[0] == 0.1f && x.value[2] == 0.3f && x.value[3] == 1.0f);
    assert_int_equal(sp_graph_expose(m->graph, 1, &x), SP_OK);
    assert_true(x.has_min && x.has_max && x.max == 1.0f && x.value[0] == 0.25f);
    assert_int_equal(sp_graph_expose(m->graph, 2, &x), SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(sp_graph_palette_expose(m->graph), 0);
    assert_int_equal(sp_graph_dropped_count(m->graph), 1);
    /* the warning, naming file and line */
    sp_diagnostics *w = NULL;
    assert_int_equal(sp_diagnostics_new(&w), SP_OK);
    sp_database_warnings(db, w);
    assert_int_equal(sp_diagnostics_count(w), 1);
    assert_int_equal(sp_diagnostics_line(w, 0), 24);
    assert_string_equal(sp_diagnostics_message(w, 0),
                        "warning: material 'm' lost node 'Volume Scatter' (VolumeScatter) in the "
                        "export: volume shaders are not rendered");
    sp_diagnostics_free(w);
    sp_database_free(db);
    tu_rmtree(dir);
    free(dir);
}

/* A minimal valid frame around `nodes`: Principled n9 as the surface. */
#define WRAP(nodes) "<graph format=\"1\">\n" nodes \
    "<node id=\"n9\" type=\"BsdfPrincipled\"/>\n<output surface=\"n9.BSDF\"/>\n</graph>\n"

static void test_errors(void **state)
{
    (void)state;
    expect_error(WRAP("<node id=\"a\" type=\"TexFoo\"/>\n"), 3,
                 "node 'a': unknown node type 'TexFoo' (see docs/format-graph.md for the "
                 "supported nodes)");
    expect_error(WRAP("<node id=\"a\" type=\"Math\"><input name=\"Valu\" value=\"1\"/></node>\n"), 3,
                 "node 'a' (Math) has no input socket 'Valu'");
    expect_error(WRAP("<node id=\"a\" type=\"Math\"><prop name=\"operation\" value=\"MUL\"/></node>\n"),
                 3, "node 'a' (Math): 'MUL' is not a value of property 'operation' (ADD SUBTRACT "
                    "MULTIPLY DIVIDE MULTIPLY_ADD POWER LOGARITHM SQRT INVERSE_SQRT ABSOLUTE "
                    "EXPONENT MINIMUM MAXIMUM LESS_THAN GREATER_THAN SIGN COMPARE SMOOTH_MIN "
                    "SMOOTH_MAX ROUND FLOOR CEIL TRUNC FRACT MODULO WRAP SNAP PINGPONG SINE "
                    "COSINE TANGENT ARCSINE ARCCOSINE ARCTANGENT ARCTAN2 SINH COSH TANH RADIANS "
                    "DEGREES)");
    expect_error(WRAP("<node id=\"a\" type=\"Math\"><prop name=\"colour\" value=\"1\"/></node>\n"),
                 3, "node 'a' (Math) has no property 'colour'");
    expect_error(WRAP("<node id=\"a\" type=\"RGB\"><output name=\"Color\" value=\"1 1 1\"/></node>\n"),
                 3, "node 'a' (RGB): output 'Color' is a color socket: its value must be 4 "
                    "numbers, not '1 1 1'");
    expect_error(WRAP("<node id=\"a\" type=\"Value\"/><node id=\"a\" type=\"Value\"/>\n"), 3,
                 "node id 'a' is used twice (first at line 3)");
    /* dangling ids, unknown sockets in links */
    expect_error(WRAP("<link from=\"zz.Value\" to=\"n9.Roughness\"/>\n"), 3,
                 "link from 'zz.Value': there is no node 'zz'");
    expect_error(WRAP("<node id=\"a\" type=\"Value\"/><link from=\"a.Val\" to=\"n9.Roughness\"/>\n"), 3,
                 "link from 'a.Val': node 'a' (Value) has no output socket 'Val'");
    expect_error(WRAP("<node id=\"a\" type=\"Value\"/><link from=\"a\" to=\"n9.Roughness\"/>\n"), 3,
                 "link from 'a' is not NODE.SOCKET");
    /* shader to non-shader */
    expect_error(WRAP("<node id=\"a\" type=\"BsdfDiffuse\"/><link from=\"a.BSDF\" to=\"n9.Roughness\"/>\n"),
                 3, "link from 'a.BSDF' to 'n9.Roughness': a shader socket cannot link to a float "
                    "socket (shader sockets link only to shader sockets)");
    expect_error(WRAP("<node id=\"a\" type=\"Value\"/><node id=\"b\" type=\"Value\"/>\n"
                      "<link from=\"a.Value\" to=\"n9.Roughness\"/>\n"
                      "<link from=\"b.Value\" to=\"n9.Roughness\"/>\n"), 5,
                 "link to 'n9.Roughness': that input is already linked");
    /* a cycle */
    expect_error(WRAP("<node id=\"a\" type=\"Math\"/>\n<node id=\"b\" type=\"Math\"/>\n"
                      "<link from=\"a.Value\" to=\"b.Value\"/>\n"
                      "<link from=\"b.Value\" to=\"a.Value_001\"/>\n"
                      "<link from=\"b.Value\" to=\"n9.Roughness\"/>\n"), 3,
                 "the graph has a cycle: a -> b -> a");
    /* missing / wrong surface */
    expect_error("<graph format=\"1\">\n<node id=\"a\" type=\"BsdfDiffuse\"/>\n</graph>\n", 2,
                 "the graph has no <output surface=\"NODE.SOCKET\">: a graph material needs a "
                 "surface shader");
    expect_error("<graph format=\"1\">\n<node id=\"a\" type=\"Value\"/>\n<output surface=\"a.Value\"/>\n"
                 "</graph>\n", 4, "output surface 'a.Value' is not a shader socket");
    expect_error("<graph format=\"1\">\n<node id=\"a\" type=\"BsdfDiffuse\"/>\n<output/>\n</graph>\n",
                 4, "<output> has no surface: a graph material needs a surface shader");
    /* children */
    expect_error(WRAP("<node id=\"a\" type=\"ValToRGB\"/>\n"), 3, "node 'a' (ValToRGB) needs a <ramp>");
    expect_error(WRAP("<node id=\"a\" type=\"TexImage\"><image file=\"textures/b.png\"/></node>\n"), 3,
                 "image file 'textures/b.png' does not exist in the database folder");
    expect_error(WRAP("<node id=\"a\" type=\"TexImage\"><image file=\"../b.png\"/></node>\n"), 3,
                 "image file '../b.png': '..' is not allowed: the reference must stay inside the folder");
    expect_error(WRAP("<node id=\"a\" type=\"TexImage\"><image file=\"textures/a.png\" "
                      "colorspace=\"Filmic sRGB\"/></node>\n"), 3,
                 "image 'textures/a.png': colorspace 'Filmic sRGB' is not one of srgb, linear, "
                 "non-color");
    /* exposes */
    expect_error(WRAP("<expose name=\"x\" node=\"n9\" socket=\"Base Color\" type=\"float\"/>\n"), 3,
                 "exposed input 'x' has type 'float' but socket 'Base Color' of node 'n9' is a "
                 "color socket");
    expect_error(WRAP("<expose name=\"x\" node=\"n9\" socket=\"Roughness\" palette=\"1\"/>\n"), 3,
                 "exposed input 'x': only a color input can be driven by a palette");
    expect_error(WRAP("<node id=\"a\" type=\"Value\"/><link from=\"a.Value\" to=\"n9.Roughness\"/>\n"
                      "<expose name=\"x\" node=\"n9\" socket=\"Roughness\"/>\n"), 4,
                 "exposed input 'x': input 'Roughness' of node 'n9' is linked, so it has no value "
                 "to replace");
    expect_error(WRAP("<expose name=\"x\" node=\"q\" socket=\"Roughness\"/>\n"), 3,
                 "exposed input 'x': there is no node 'q'");
    /* both a graph and parameters: the schema */
    {
        char *dir = make_db("<roughness value=\"0.5\"/>\n" WRAP(""));
        sp_diagnostics *d = NULL;
        assert_int_equal(sp_diagnostics_new(&d), SP_OK);
        sp_database *db = NULL;
        assert_int_equal(sp_database_open(dir, d, &db), SP_ERROR_INVALID_INPUT);
        assert_true(sp_diagnostics_count(d) >= 1);
        sp_diagnostics_free(d);
        tu_rmtree(dir);
        free(dir);
    }
}

/* synthpipe check: exit 0 with the warning on stderr naming file:line; a
 * broken graph: exit 2 with its message. */
static void test_check_cli(void **state)
{
    (void)state;
    char *dir = make_db(good);
    char cmd[1024];
    snprintf(cmd, sizeof cmd, "%s check --db %s", SP_CLI_PATH, dir);
    char *out = NULL;
    assert_int_equal(tu_run(cmd, &out), 0);
    assert_non_null(strstr(out, "materials/m.xml:24: warning: material 'm' lost node 'Volume "
                                "Scatter' (VolumeScatter) in the export"));
    free(out);
    tu_rmtree(dir);
    free(dir);
    dir = make_db(WRAP("<node id=\"a\" type=\"TexFoo\"/>\n"));
    snprintf(cmd, sizeof cmd, "%s check --db %s", SP_CLI_PATH, dir);
    out = NULL;
    assert_int_equal(tu_run(cmd, &out), 2);
    assert_non_null(strstr(out, "materials/m.xml:3: node 'a': unknown node type 'TexFoo'"));
    free(out);
    tu_rmtree(dir);
    free(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_registry),
        cmocka_unit_test(test_valid_graph),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_check_cli),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
