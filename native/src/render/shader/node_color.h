/*
 * node_color.h - Blender 3.4 / Cycles colour nodes as pure functions:
 * Mix / MixRGB (every blend mode), ColorRamp (Blender's colour band and the
 * 256-entry table Cycles interpolates), RGB Curves / Vector Curves / Float
 * Curve (table lookup), Separate / Combine RGB, HSV, XYZ, Color,
 * Hue/Saturation/Value, Bright/Contrast, Gamma, Invert, RGB to BW, Blackbody,
 * Wavelength.
 *
 * Semantics are those of Cycles 3.4 (svm_mix.h, svm_color_util.h,
 * svm_ramp.h, svm_hsv.h, svm_brightness.h, svm_gamma.h, svm_invert.h,
 * svm_blackbody.h, svm_wavelength.h, svm_sepcomb_*.h, util/color.h) and of
 * Blender's colour band evaluation, checked point by point against Blender
 * 3.4 within 1e-4 (tests/blender/, label blender; docs/shader-nodes.md).
 *
 * Colours are linear scene-referred Rec.709 RGB in an sp__v3 (x = R, y = G,
 * z = B); alpha only where a node has it.  Every function is pure: no
 * globals, no allocation, thread-safe.  Parse functions take the Blender RNA
 * enum identifier as written in the graph file and return 0 (setting *out)
 * or -1 for an unknown identifier.
 */
#ifndef SP_RENDER_SHADER_NODE_COLOR_H
#define SP_RENDER_SHADER_NODE_COLOR_H

#include "render/vecmath.h"

/* ---- Mix (ShaderNodeMix, 3.4) and MixRGB (ShaderNodeMixRGB) ------------ */

typedef enum sp__svm_mix_blend {
    SP__SVM_MIX_MIX = 0,
    SP__SVM_MIX_ADD = 1,
    SP__SVM_MIX_MULTIPLY = 2,
    SP__SVM_MIX_SUBTRACT = 3,
    SP__SVM_MIX_SCREEN = 4,
    SP__SVM_MIX_DIVIDE = 5,
    SP__SVM_MIX_DIFFERENCE = 6,
    SP__SVM_MIX_DARKEN = 7,
    SP__SVM_MIX_LIGHTEN = 8,
    SP__SVM_MIX_OVERLAY = 9,
    SP__SVM_MIX_DODGE = 10,
    SP__SVM_MIX_BURN = 11,
    SP__SVM_MIX_HUE = 12,
    SP__SVM_MIX_SATURATION = 13,
    SP__SVM_MIX_VALUE = 14,
    SP__SVM_MIX_COLOR = 15,
    SP__SVM_MIX_SOFT_LIGHT = 16,
    SP__SVM_MIX_LINEAR_LIGHT = 17
} sp__svm_mix_blend;

/* prop "blend_type": "MIX", "DARKEN", ..., "VALUE" (Blender 3.4's 18). */
int sp__svm_mix_blend_type_parse(const char *blender_identifier, int *out);

typedef enum sp__svm_mix_data_type {
    SP__SVM_MIX_DATA_FLOAT = 0,
    SP__SVM_MIX_DATA_VECTOR = 1,
    SP__SVM_MIX_DATA_RGBA = 2
} sp__svm_mix_data_type;

/* prop "data_type" of ShaderNodeMix: "FLOAT", "VECTOR", "RGBA". */
int sp__svm_mix_data_type_parse(const char *blender_identifier, int *out);

typedef enum sp__svm_mix_factor_mode {
    SP__SVM_MIX_FACTOR_UNIFORM = 0,
    SP__SVM_MIX_FACTOR_NON_UNIFORM = 1
} sp__svm_mix_factor_mode;

/* prop "factor_mode" of ShaderNodeMix: "UNIFORM", "NON_UNIFORM". */
int sp__svm_mix_factor_mode_parse(const char *blender_identifier, int *out);

/* Colour mix, data_type RGBA: inputs "Factor_Float", "A_Color", "B_Color";
 * output "Result_Color".  clamp_factor clamps the factor to [0, 1] first,
 * clamp_result the result's components after.
 * ShaderNodeMixRGB ("Fac", "Color1", "Color2" -> "Color") is the same call
 * with clamp_factor = 1 (Cycles always clamps its factor) and clamp_result =
 * its "use_clamp"; its "use_alpha" is ignored by Cycles, so here too. */
sp__v3 sp__svm_mix_color(sp__svm_mix_blend blend, float fac, sp__v3 a, sp__v3 b, int clamp_factor,
                         int clamp_result);

/* data_type FLOAT: "Factor_Float", "A_Float", "B_Float" -> "Result_Float":
 * a + t (b - a), t clamped to [0, 1] when clamp_factor. */
float sp__svm_mix_float(float fac, float a, float b, int clamp_factor);

/* data_type VECTOR, factor_mode UNIFORM ("Factor_Float") or NON_UNIFORM
 * ("Factor_Vector", one factor per component): "A_Vector", "B_Vector" ->
 * "Result_Vector"; factor clamped to [0, 1] when clamp_factor. */
sp__v3 sp__svm_mix_vector(float fac, sp__v3 a, sp__v3 b, int clamp_factor);
sp__v3 sp__svm_mix_vector_non_uniform(sp__v3 fac, sp__v3 a, sp__v3 b, int clamp_factor);

/* ---- ColorRamp (ShaderNodeValToRGB) ------------------------------------ */

typedef enum sp__svm_ramp_interpolation {
    SP__SVM_RAMP_LINEAR = 0,
    SP__SVM_RAMP_EASE = 1,
    SP__SVM_RAMP_B_SPLINE = 2,
    SP__SVM_RAMP_CARDINAL = 3,
    SP__SVM_RAMP_CONSTANT = 4
} sp__svm_ramp_interpolation;

/* <ramp interpolation="...">: "EASE", "CARDINAL", "LINEAR", "B_SPLINE",
 * "CONSTANT". */
int sp__svm_ramp_interpolation_parse(const char *blender_identifier, int *out);

typedef enum sp__svm_ramp_color_mode {
    SP__SVM_RAMP_COLOR_RGB = 0,
    SP__SVM_RAMP_COLOR_HSV = 1,
    SP__SVM_RAMP_COLOR_HSL = 2
} sp__svm_ramp_color_mode;

/* <ramp color_mode="...">: "RGB", "HSV", "HSL". */
int sp__svm_ramp_color_mode_parse(const char *blender_identifier, int *out);

typedef enum sp__svm_ramp_hue_interpolation {
    SP__SVM_RAMP_HUE_NEAR = 0,
    SP__SVM_RAMP_HUE_FAR = 1,
    SP__SVM_RAMP_HUE_CW = 2,
    SP__SVM_RAMP_HUE_CCW = 3
} sp__svm_ramp_hue_interpolation;

/* <ramp hue_interpolation="...">: "NEAR", "FAR", "CW", "CCW". */
int sp__svm_ramp_hue_interpolation_parse(const char *blender_identifier, int *out);

/* Blender's limit on colour band stops (MAXCOLORBAND). */
#define SP__SVM_RAMP_MAX_STOPS 32
/* Cycles' table size for ramps and curves (RAMP_TABLE_SIZE). */
#define SP__SVM_RAMP_TABLE_SIZE 256

typedef struct sp__svm_ramp_stop {
    float position;  /* <stop position>, any value (Blender keeps [0, 1]) */
    float color[4];  /* <stop color>: linear RGBA */
} sp__svm_ramp_stop;

/* A colour band as the file carries it (stops in any order: they are sorted
 * by position, stably, as Blender keeps them). */
typedef struct sp__svm_colorband {
    sp__svm_ramp_interpolation interpolation;
    sp__svm_ramp_color_mode color_mode;
    sp__svm_ramp_hue_interpolation hue_interpolation;
    int stop_count;  /* 1 .. SP__SVM_RAMP_MAX_STOPS */
    sp__svm_ramp_stop stops[SP__SVM_RAMP_MAX_STOPS];
} sp__svm_colorband;

/* Blender's colour band evaluation at pos (BKE_colorband_evaluate): writes
 * RGBA to out.  stop_count outside 1..SP__SVM_RAMP_MAX_STOPS gives (0,0,0,0).
 */
void sp__svm_colorband_evaluate(const sp__svm_colorband *band, float pos, float out[4]);

/* What Cycles renders: the band sampled by Blender at i / 255 into 256 RGBA
 * entries, interpolated linearly between entries (except CONSTANT). */
typedef struct sp__svm_ramp_table {
    float rgba[SP__SVM_RAMP_TABLE_SIZE][4];
    int interpolate;  /* 0 for CONSTANT */
} sp__svm_ramp_table;

/* Fills *out from a colour band (once per material, at compile time). */
void sp__svm_ramp_table_build(const sp__svm_colorband *band, sp__svm_ramp_table *out);

/* The ColorRamp node: input "Fac" (clamped to [0, 1]); outputs "Color"
 * (out_color) and "Alpha" (*out_alpha); either may be NULL. */
void sp__svm_color_ramp(const sp__svm_ramp_table *table, float fac, sp__v3 *out_color,
                        float *out_alpha);

/* ---- RGB Curves, Vector Curves, Float Curve ---------------------------- */

/* What Cycles renders for a curve node: Blender's curve mapping sampled at
 * SP__SVM_RAMP_TABLE_SIZE points t_i = min_x + i / 255 (max_x - min_x), per
 * channel (RGB Curves: curve c of the combined curve "C" of t; Vector Curves:
 * curve X, Y, Z of t; Float Curve: channel 0 only), and looked up linearly
 * with Fac-relative position (v - min_x) / (max_x - min_x); outside [0, 1]
 * the end segments are extrapolated when `extrapolate` (the mapping's extend
 * "EXTRAPOLATED"), else the end values are held.  The exporter writes this
 * table (docs/format-graph.md, <curve>), as Blender computes it. */
typedef struct sp__svm_curve_table {
    float min_x, max_x;
    int extrapolate;
    float values[SP__SVM_RAMP_TABLE_SIZE][3];
} sp__svm_curve_table;

/* "HORIZONTAL" (0), "EXTRAPOLATED" (1): <curve extend="...">. */
int sp__svm_curve_extend_parse(const char *blender_identifier, int *out);

/* RGB Curves ("Fac", "Color" -> "Color") and Vector Curves ("Fac", "Vector"
 * -> "Vector"): in + fac (curve(in) - in) per component. */
sp__v3 sp__svm_rgb_curves(const sp__svm_curve_table *table, float fac, sp__v3 in);
sp__v3 sp__svm_vector_curves(const sp__svm_curve_table *table, float fac, sp__v3 in);
/* Float Curve ("Factor", "Value" -> "Value"). */
float sp__svm_float_curve(const sp__svm_curve_table *table, float fac, float value);

/* ---- Separate / Combine ------------------------------------------------ */

typedef enum sp__svm_color_space_mode {
    SP__SVM_COLOR_MODE_RGB = 0,
    SP__SVM_COLOR_MODE_HSV = 1,
    SP__SVM_COLOR_MODE_HSL = 2
} sp__svm_color_space_mode;

/* prop "mode" of ShaderNodeSeparateColor / ShaderNodeCombineColor: "RGB",
 * "HSV", "HSL". */
int sp__svm_color_mode_parse(const char *blender_identifier, int *out);

/* Separate Color ("Color" -> "Red", "Green", "Blue" = x, y, z of the
 * result; for HSV/HSL these are H, S, V/L).  Separate RGB ("Image" -> R, G,
 * B) is mode RGB, Separate HSV ("Color" -> H, S, V) mode HSV. */
sp__v3 sp__svm_separate_color(sp__svm_color_space_mode mode, sp__v3 color);
/* Combine Color ("Red", "Green", "Blue" -> "Color"); Combine RGB
 * ("R","G","B" -> "Image") is mode RGB, Combine HSV ("H","S","V" -> "Color")
 * mode HSV.  Separate/Combine XYZ are the identity on the components. */
sp__v3 sp__svm_combine_color(sp__svm_color_space_mode mode, sp__v3 components);

/* Cycles' colour-space helpers (util/color.h), exposed for tests. */
sp__v3 sp__svm_rgb_to_hsv(sp__v3 rgb);
sp__v3 sp__svm_hsv_to_rgb(sp__v3 hsv);
sp__v3 sp__svm_rgb_to_hsl(sp__v3 rgb);
sp__v3 sp__svm_hsl_to_rgb(sp__v3 hsl);

/* ---- Colour adjustments ------------------------------------------------ */

/* Hue/Saturation/Value: "Hue", "Saturation", "Value", "Fac", "Color" ->
 * "Color". */
sp__v3 sp__svm_hue_saturation_value(float hue, float saturation, float value, float fac,
                                    sp__v3 color);
/* Bright/Contrast: "Color", "Bright", "Contrast" -> "Color". */
sp__v3 sp__svm_bright_contrast(sp__v3 color, float bright, float contrast);
/* Gamma: "Color", "Gamma" -> "Color". */
sp__v3 sp__svm_gamma(sp__v3 color, float gamma);
/* Invert: "Fac", "Color" -> "Color". */
sp__v3 sp__svm_invert(float fac, sp__v3 color);
/* RGB to BW: "Color" -> "Val" (the luminance, as sp__svm_color_to_float). */
float sp__svm_rgb_to_bw(sp__v3 color);

/* ---- Light colours ----------------------------------------------------- */

/* Blackbody: "Temperature" (kelvin) -> "Color": Cycles' piecewise fit in
 * scene linear Rec.709, negative components clamped to 0. */
sp__v3 sp__svm_blackbody(float temperature);
/* Wavelength: "Wavelength" (nm) -> "Color": CIE 1931 colour matching
 * (380..780 nm, 5 nm steps, linear in between, held outside) to Rec.709
 * through Blender's XYZ -> scene linear matrix, scaled by 1 / 2.52, negative
 * components clamped to 0. */
sp__v3 sp__svm_wavelength(float wavelength_nm);

#endif
