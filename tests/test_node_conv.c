/*
 * test_node_conv.c - the converter and colour node library
 * (render/shader/node_math.h, node_color.h): every Blender 3.4 identifier
 * parses to a distinct value and unknown ones are refused; the ColorRamp
 * table is the colour band sampled at i / 255 and its lookup interpolates
 * between entries (not for CONSTANT); stops given in any order give the same
 * band; the curve lookup holds or extrapolates the end segments; Mapping's
 * TEXTURE type inverts POINT; the "safe" conventions (division, roots,
 * logarithms by zero or of negatives give 0).  The agreement with Blender
 * itself, node by node, is tests/conv_nodes.py (ctest conv_nodes_blender).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "render/shader/node_color.h"
#include "render/shader/node_math.h"

typedef int (*parse_fn)(const char *, int *);

/* All identifiers of one enum parse, to pairwise distinct values; unknown
 * identifiers, case variants and NULL give -1 and leave *out alone. */
static void check_enum(parse_fn parse, const char *const *ids, size_t n)
{
    int seen[64];
    assert_true(n <= 64);
    for (size_t i = 0; i < n; i++) {
        int v = -12345;
        assert_int_equal(parse(ids[i], &v), 0);
        assert_int_not_equal(v, -12345);
        for (size_t j = 0; j < i; j++)
            assert_int_not_equal(seen[j], v);
        seen[i] = v;
    }
    int v = 777;
    assert_int_equal(parse("NOT_AN_IDENTIFIER", &v), -1);
    assert_int_equal(parse("", &v), -1);
    assert_int_equal(parse(NULL, &v), -1);
    char lower[64];
    snprintf(lower, sizeof lower, "%s", ids[0]);
    for (char *c = lower; *c; c++)
        *c = (char)tolower((unsigned char)*c);
    assert_int_equal(parse(lower, &v), -1);
    assert_int_equal(v, 777);
}

#define N(a) (sizeof(a) / sizeof((a)[0]))

/* Blender 3.4's RNA enum items (bpy: node.bl_rna.properties[...].enum_items). */
static const char *const math_ids[] = {
    "ADD", "SUBTRACT", "MULTIPLY", "DIVIDE", "MULTIPLY_ADD", "POWER", "LOGARITHM", "SQRT",
    "INVERSE_SQRT", "ABSOLUTE", "EXPONENT", "MINIMUM", "MAXIMUM", "LESS_THAN", "GREATER_THAN",
    "SIGN", "COMPARE", "SMOOTH_MIN", "SMOOTH_MAX", "ROUND", "FLOOR", "CEIL", "TRUNC", "FRACT",
    "MODULO", "WRAP", "SNAP", "PINGPONG", "SINE", "COSINE", "TANGENT", "ARCSINE", "ARCCOSINE",
    "ARCTANGENT", "ARCTAN2", "SINH", "COSH", "TANH", "RADIANS", "DEGREES"};
static const char *const vmath_ids[] = {
    "ADD", "SUBTRACT", "MULTIPLY", "DIVIDE", "MULTIPLY_ADD", "CROSS_PRODUCT", "PROJECT",
    "REFLECT", "REFRACT", "FACEFORWARD", "DOT_PRODUCT", "DISTANCE", "LENGTH", "SCALE",
    "NORMALIZE", "ABSOLUTE", "MINIMUM", "MAXIMUM", "FLOOR", "CEIL", "FRACTION", "MODULO", "WRAP",
    "SNAP", "SINE", "COSINE", "TANGENT"};
static const char *const blend_ids[] = {
    "MIX", "DARKEN", "MULTIPLY", "BURN", "LIGHTEN", "SCREEN", "DODGE", "ADD", "OVERLAY",
    "SOFT_LIGHT", "LINEAR_LIGHT", "DIFFERENCE", "SUBTRACT", "DIVIDE", "HUE", "SATURATION",
    "COLOR", "VALUE"};
static const char *const map_range_ids[] = {"LINEAR", "STEPPED", "SMOOTHSTEP", "SMOOTHERSTEP"};
static const char *const map_range_data_ids[] = {"FLOAT", "FLOAT_VECTOR"};
static const char *const clamp_ids[] = {"MINMAX", "RANGE"};
static const char *const mapping_ids[] = {"POINT", "TEXTURE", "VECTOR", "NORMAL"};
static const char *const mix_data_ids[] = {"FLOAT", "VECTOR", "RGBA"};
static const char *const mix_factor_ids[] = {"UNIFORM", "NON_UNIFORM"};
static const char *const ramp_interp_ids[] = {"EASE", "CARDINAL", "LINEAR", "B_SPLINE",
                                              "CONSTANT"};
static const char *const ramp_mode_ids[] = {"RGB", "HSV", "HSL"};
static const char *const ramp_hue_ids[] = {"NEAR", "FAR", "CW", "CCW"};
static const char *const extend_ids[] = {"HORIZONTAL", "EXTRAPOLATED"};

static void identifiers(void **state)
{
    (void)state;
    check_enum(sp__svm_math_operation_parse, math_ids, N(math_ids));
    check_enum(sp__svm_vector_math_operation_parse, vmath_ids, N(vmath_ids));
    check_enum(sp__svm_mix_blend_type_parse, blend_ids, N(blend_ids));
    check_enum(sp__svm_map_range_interpolation_type_parse, map_range_ids, N(map_range_ids));
    check_enum(sp__svm_map_range_data_type_parse, map_range_data_ids, N(map_range_data_ids));
    check_enum(sp__svm_clamp_type_parse, clamp_ids, N(clamp_ids));
    check_enum(sp__svm_mapping_vector_type_parse, mapping_ids, N(mapping_ids));
    check_enum(sp__svm_mix_data_type_parse, mix_data_ids, N(mix_data_ids));
    check_enum(sp__svm_mix_factor_mode_parse, mix_factor_ids, N(mix_factor_ids));
    check_enum(sp__svm_ramp_interpolation_parse, ramp_interp_ids, N(ramp_interp_ids));
    check_enum(sp__svm_ramp_color_mode_parse, ramp_mode_ids, N(ramp_mode_ids));
    check_enum(sp__svm_ramp_hue_interpolation_parse, ramp_hue_ids, N(ramp_hue_ids));
    check_enum(sp__svm_color_mode_parse, ramp_mode_ids, N(ramp_mode_ids));
    check_enum(sp__svm_curve_extend_parse, extend_ids, N(extend_ids));
    /* the values the header documents */
    int v;
    assert_int_equal(sp__svm_math_operation_parse("SMOOTH_MAX", &v), 0);
    assert_int_equal(v, SP__SVM_MATH_SMOOTH_MAX);
    assert_int_equal(sp__svm_vector_math_operation_parse("FACEFORWARD", &v), 0);
    assert_int_equal(v, SP__SVM_VMATH_FACEFORWARD);
    assert_int_equal(sp__svm_mix_blend_type_parse("LINEAR_LIGHT", &v), 0);
    assert_int_equal(v, SP__SVM_MIX_LINEAR_LIGHT);
    assert_int_equal(sp__svm_curve_extend_parse("EXTRAPOLATED", &v), 0);
    assert_int_equal(v, 1);
}

static sp__svm_colorband band4(sp__svm_ramp_interpolation ip, sp__svm_ramp_color_mode mode)
{
    sp__svm_colorband b;
    memset(&b, 0, sizeof b);
    b.interpolation = ip;
    b.color_mode = mode;
    b.hue_interpolation = SP__SVM_RAMP_HUE_FAR;
    b.stop_count = 4;
    const float pos[4] = {0.1f, 0.35f, 0.6f, 0.85f};
    const float col[4][4] = {{0.9f, 0.1f, 0.05f, 1.0f}, {0.1f, 0.8f, 0.3f, 0.5f},
                             {0.2f, 0.3f, 0.95f, 0.0f}, {1.0f, 0.9f, 0.2f, 1.0f}};
    for (int i = 0; i < 4; i++) {
        b.stops[i].position = pos[i];
        memcpy(b.stops[i].color, col[i], sizeof col[i]);
    }
    return b;
}

static void ramp_table(void **state)
{
    (void)state;
    for (int ip = 0; ip <= SP__SVM_RAMP_CONSTANT; ip++) {
        for (int mode = 0; mode <= SP__SVM_RAMP_COLOR_HSL; mode++) {
            sp__svm_colorband b = band4((sp__svm_ramp_interpolation)ip,
                                        (sp__svm_ramp_color_mode)mode);
            sp__svm_ramp_table t;
            sp__svm_ramp_table_build(&b, &t);
            assert_int_equal(t.interpolate, ip != SP__SVM_RAMP_CONSTANT);
            /* the same band with its stops reversed in the file */
            sp__svm_colorband r = b;
            for (int i = 0; i < 4; i++)
                r.stops[i] = b.stops[3 - i];
            sp__svm_ramp_table tr;
            sp__svm_ramp_table_build(&r, &tr);
            assert_memory_equal(&t, &tr, sizeof t);
            for (int i = 0; i < SP__SVM_RAMP_TABLE_SIZE; i++) {
                float e[4];
                sp__svm_colorband_evaluate(&b, (float)i / 255.0f, e);
                assert_memory_equal(e, t.rgba[i], sizeof e);
                sp__v3 c;
                float a;
                sp__svm_color_ramp(&t, (float)i / 255.0f, &c, &a);
                assert_float_equal(c.x, e[0], 1e-6f);
                assert_float_equal(c.z, e[2], 1e-6f);
                assert_float_equal(a, e[3], 1e-6f);
            }
            /* between entries: linear, or the lower entry for CONSTANT */
            sp__v3 c;
            float a;
            sp__svm_color_ramp(&t, 100.25f / 255.0f, &c, &a);
            float want = ip == SP__SVM_RAMP_CONSTANT
                             ? t.rgba[100][0]
                             : 0.75f * t.rgba[100][0] + 0.25f * t.rgba[101][0];
            assert_float_equal(c.x, want, 1e-5f);
            /* Fac is clamped to [0, 1] */
            sp__svm_color_ramp(&t, -3.0f, &c, &a);
            assert_float_equal(c.y, t.rgba[0][1], 0.0f);
            sp__svm_color_ramp(&t, 7.0f, &c, NULL);
            assert_float_equal(c.y, t.rgba[255][1], 0.0f);
            sp__svm_color_ramp(&t, NAN, &c, &a);
            assert_false(isnan(c.x));
        }
    }
    /* before the first and after the last stop: the end colours (linear) */
    sp__svm_colorband b = band4(SP__SVM_RAMP_LINEAR, SP__SVM_RAMP_COLOR_RGB);
    float e[4];
    sp__svm_colorband_evaluate(&b, 0.0f, e);
    assert_float_equal(e[0], 0.9f, 0.0f);
    sp__svm_colorband_evaluate(&b, 1.0f, e);
    assert_float_equal(e[1], 0.9f, 0.0f);
    /* half way between two stops */
    sp__svm_colorband_evaluate(&b, 0.475f, e);
    assert_float_equal(e[1], 0.55f, 1e-6f);
    /* no stops: zero */
    b.stop_count = 0;
    sp__svm_colorband_evaluate(&b, 0.5f, e);
    assert_float_equal(e[0] + e[1] + e[2] + e[3], 0.0f, 0.0f);
}

static void curve_lookup(void **state)
{
    (void)state;
    sp__svm_curve_table t;
    memset(&t, 0, sizeof t);
    t.min_x = -1.0f;
    t.max_x = 1.0f;
    for (int i = 0; i < SP__SVM_RAMP_TABLE_SIZE; i++)
        for (int k = 0; k < 3; k++)
            t.values[i][k] = (float)(k + 1) * (float)i / 255.0f; /* y = (k + 1) (x + 1) / 2 */
    t.extrapolate = 1;
    sp__v3 r = sp__svm_rgb_curves(&t, 1.0f, sp__v3_make(0.0f, 3.0f, -2.0f));
    assert_float_equal(r.x, 0.5f, 1e-5f);
    assert_float_equal(r.y, 4.0f, 1e-4f);  /* extrapolated: 2 (3 + 1) / 2 */
    assert_float_equal(r.z, -1.5f, 1e-4f); /* 3 (-2 + 1) / 2 */
    t.extrapolate = 0;
    r = sp__svm_vector_curves(&t, 1.0f, sp__v3_make(0.0f, 3.0f, -2.0f));
    assert_float_equal(r.y, 2.0f, 1e-6f); /* held */
    assert_float_equal(r.z, 0.0f, 1e-6f);
    /* Fac blends with the input */
    r = sp__svm_rgb_curves(&t, 0.25f, sp__v3_make(0.0f, 0.0f, 0.0f));
    assert_float_equal(r.x, 0.125f, 1e-6f);
    assert_float_equal(sp__svm_float_curve(&t, 0.0f, 0.3f), 0.3f, 0.0f);
    assert_float_equal(sp__svm_float_curve(&t, 1.0f, 0.5f), 0.75f, 1e-5f);
}

static void curve_from_points(void **state)
{
    (void)state;
    /* the default straight curves: the table is the identity (Float) */
    sp__svm_curve_point line[2] = {{0.0f, 0.0f, SP__SVM_CURVE_HANDLE_AUTO},
                                   {1.0f, 1.0f, SP__SVM_CURVE_HANDLE_AUTO}};
    sp__svm_curve_mapping m;
    memset(&m, 0, sizeof m);
    m.kind = SP__SVM_CURVE_FLOAT;
    m.curves[0].point_count = 2;
    m.curves[0].points = line;
    m.clip_max_x = m.clip_max_y = 1.0f;
    m.extrapolate = 1;
    sp__svm_curve_table t;
    assert_int_equal(sp__svm_curve_table_from_mapping(&m, &t), 0);
    assert_float_equal(t.min_x, 0.0f, 0.0f);
    assert_float_equal(t.max_x, 1.0f, 0.0f);
    for (int i = 0; i < SP__SVM_RAMP_TABLE_SIZE; i++)
        assert_float_equal(t.values[i][0], (float)i / 255.0f, 1e-5f);
    /* RGB: R G B C all straight, so each channel is the identity too */
    m.kind = SP__SVM_CURVE_RGB;
    for (int k = 1; k < 4; k++)
        m.curves[k] = m.curves[0];
    assert_int_equal(sp__svm_curve_table_from_mapping(&m, &t), 0);
    assert_float_equal(t.values[128][1], 128.0f / 255.0f, 1e-5f);
    /* a vector handle in the middle: the curve passes through the point (up
     * to Blender's sampling, which cuts the corner between table entries) */
    sp__svm_curve_point kink[3] = {{0.0f, 0.0f, SP__SVM_CURVE_HANDLE_VECTOR},
                                   {0.5f, 1.0f, SP__SVM_CURVE_HANDLE_VECTOR},
                                   {1.0f, 0.0f, SP__SVM_CURVE_HANDLE_VECTOR}};
    m.kind = SP__SVM_CURVE_FLOAT;
    m.curves[0].point_count = 3;
    m.curves[0].points = kink;
    assert_int_equal(sp__svm_curve_table_from_mapping(&m, &t), 0);
    assert_float_equal(sp__svm_float_curve(&t, 1.0f, 0.5f), 1.0f, 5e-3f);
    assert_float_equal(sp__svm_float_curve(&t, 1.0f, 0.25f), 0.5f, 1e-3f);
    /* refused: one point, x descending, too many points; *out untouched */
    sp__svm_curve_table before = t;
    m.curves[0].point_count = 1;
    assert_int_equal(sp__svm_curve_table_from_mapping(&m, &t), -1);
    sp__svm_curve_point back[2] = {{1.0f, 0.0f, SP__SVM_CURVE_HANDLE_AUTO},
                                   {0.0f, 1.0f, SP__SVM_CURVE_HANDLE_AUTO}};
    m.curves[0].point_count = 2;
    m.curves[0].points = back;
    assert_int_equal(sp__svm_curve_table_from_mapping(&m, &t), -1);
    m.curves[0].point_count = SP__SVM_CURVE_MAX_POINTS + 1;
    assert_int_equal(sp__svm_curve_table_from_mapping(&m, &t), -1);
    assert_memory_equal(&before, &t, sizeof t);
    int v;
    assert_int_equal(sp__svm_curve_handle_parse("AUTO_CLAMPED", &v), 0);
    assert_int_equal(v, SP__SVM_CURVE_HANDLE_AUTO_CLAMPED);
    assert_int_equal(sp__svm_curve_handle_parse("FREE", &v), -1);
}

static void mapping_inverse(void **state)
{
    (void)state;
    sp__v3 loc = sp__v3_make(0.5f, -1.0f, 2.0f), rot = sp__v3_make(0.3f, -0.7f, 1.9f),
           scale = sp__v3_make(1.0f, 2.0f, 0.5f);
    for (int i = 0; i < 50; i++) {
        sp__v3 v = sp__v3_make(sinf((float)i), cosf(1.7f * (float)i) * 3.0f, (float)i * 0.1f - 2.0f);
        sp__v3 p = sp__svm_mapping(SP__SVM_MAPPING_POINT, v, loc, rot, scale);
        sp__v3 q = sp__svm_mapping(SP__SVM_MAPPING_TEXTURE, p, loc, rot, scale);
        assert_float_equal(q.x, v.x, 1e-5f);
        assert_float_equal(q.y, v.y, 1e-5f);
        assert_float_equal(q.z, v.z, 1e-5f);
        sp__v3 n = sp__svm_mapping(SP__SVM_MAPPING_NORMAL, v, loc, rot, scale);
        assert_float_equal(sp__v3_length(n), 1.0f, 1e-5f);
    }
}

static void safe_conventions(void **state)
{
    (void)state;
    assert_float_equal(sp__svm_math(SP__SVM_MATH_DIVIDE, 3.0f, 0.0f, 0.0f, 0), 0.0f, 0.0f);
    assert_float_equal(sp__svm_math(SP__SVM_MATH_SQRT, -4.0f, 0.0f, 0.0f, 0), 0.0f, 0.0f);
    assert_float_equal(sp__svm_math(SP__SVM_MATH_INVERSE_SQRT, 0.0f, 0.0f, 0.0f, 0), 0.0f, 0.0f);
    assert_float_equal(sp__svm_math(SP__SVM_MATH_LOGARITHM, -1.0f, 2.0f, 0.0f, 0), 0.0f, 0.0f);
    assert_float_equal(sp__svm_math(SP__SVM_MATH_POWER, -2.0f, 0.5f, 0.0f, 0), 0.0f, 0.0f);
    assert_float_equal(sp__svm_math(SP__SVM_MATH_POWER, -2.0f, 3.0f, 0.0f, 0), -8.0f, 0.0f);
    assert_float_equal(sp__svm_math(SP__SVM_MATH_MODULO, 5.0f, 0.0f, 0.0f, 0), 0.0f, 0.0f);
    assert_float_equal(sp__svm_math(SP__SVM_MATH_ADD, 0.7f, 0.6f, 0.0f, 1), 1.0f, 0.0f);
    assert_float_equal(sp__svm_math(SP__SVM_MATH_ARCSINE, 2.0f, 0.0f, 0.0f, 0), SP__PI / 2, 1e-6f);
    sp__v3 v;
    float f = -1.0f;
    sp__svm_vector_math(SP__SVM_VMATH_NORMALIZE, sp__v3_make(0, 0, 0), sp__v3_make(0, 0, 0),
                        sp__v3_make(0, 0, 0), 1.0f, &v, &f);
    assert_float_equal(v.x + v.y + v.z, 0.0f, 0.0f);
    assert_float_equal(f, 0.0f, 0.0f);
    sp__svm_vector_math(SP__SVM_VMATH_PROJECT, sp__v3_make(1, 2, 3), sp__v3_make(0, 0, 0),
                        sp__v3_make(0, 0, 0), 1.0f, &v, NULL);
    assert_float_equal(v.x + v.y + v.z, 0.0f, 0.0f);
    assert_true(sp__svm_vector_math_has_value_output(SP__SVM_VMATH_LENGTH));
    assert_false(sp__svm_vector_math_has_value_output(SP__SVM_VMATH_SCALE));
    /* Map Range with From Min = From Max gives 0 (float) or To Min (vector) */
    assert_float_equal(sp__svm_map_range(SP__SVM_MAP_RANGE_LINEAR, 0.5f, 1.0f, 1.0f, 2.0f, 3.0f,
                                         4.0f, 0),
                       0.0f, 0.0f);
    sp__v3 mr = sp__svm_map_range_vector(SP__SVM_MAP_RANGE_LINEAR, sp__v3_make(0.5f, 0, 0),
                                         sp__v3_make(1, 0, 0), sp__v3_make(1, 1, 1),
                                         sp__v3_make(2, 0, 0), sp__v3_make(3, 1, 1),
                                         sp__v3_make(4, 4, 4), 0);
    assert_float_equal(mr.x, 2.0f, 0.0f);
    /* conversions */
    assert_float_equal(sp__svm_vector_to_float(sp__v3_make(1, 2, 6)), 3.0f, 1e-6f);
    assert_float_equal(sp__svm_color_to_float(sp__v3_make(1, 1, 1)), 1.0f, 1e-6f);
    assert_float_equal(sp__svm_rgb_to_bw(sp__v3_make(0, 1, 0)), SP__SVM_RGB_TO_Y_G, 0.0f);
    /* light colours: zero outside the visible range, non-negative */
    sp__v3 w = sp__svm_wavelength(780.0f);
    assert_float_equal(w.x + w.y + w.z, 0.0f, 0.0f);
    w = sp__svm_wavelength(NAN);
    assert_float_equal(w.x + w.y + w.z, 0.0f, 0.0f);
    for (float t = 0.0f; t < 20000.0f; t += 97.0f) {
        sp__v3 b = sp__svm_blackbody(t);
        assert_true(b.x >= 0.0f && b.y >= 0.0f && b.z >= 0.0f);
    }
}

static void hsv_round_trip(void **state)
{
    (void)state;
    for (int i = 0; i < 200; i++) {
        sp__v3 c = sp__v3_make(0.5f + 0.5f * sinf((float)i), 0.5f + 0.5f * cosf(0.37f * (float)i),
                               fmodf(0.113f * (float)i, 1.0f));
        sp__v3 h = sp__svm_hsv_to_rgb(sp__svm_rgb_to_hsv(c));
        assert_float_equal(h.x, c.x, 1e-5f);
        assert_float_equal(h.y, c.y, 1e-5f);
        assert_float_equal(h.z, c.z, 1e-5f);
        sp__v3 l = sp__svm_hsl_to_rgb(sp__svm_rgb_to_hsl(c));
        assert_float_equal(l.x, c.x, 1e-5f);
        assert_float_equal(l.z, c.z, 1e-5f);
        sp__v3 s = sp__svm_combine_color(SP__SVM_COLOR_MODE_HSV,
                                         sp__svm_separate_color(SP__SVM_COLOR_MODE_HSV, c));
        assert_float_equal(s.y, c.y, 1e-5f);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(identifiers),     cmocka_unit_test(ramp_table),
        cmocka_unit_test(curve_lookup),    cmocka_unit_test(curve_from_points),
        cmocka_unit_test(mapping_inverse),
        cmocka_unit_test(safe_conventions), cmocka_unit_test(hsv_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
