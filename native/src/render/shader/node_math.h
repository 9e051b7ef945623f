/*
 * node_math.h - Blender 3.4 / Cycles converter nodes as pure functions:
 * Math, Vector Math, Map Range, Clamp, Mapping, and Cycles' implicit socket
 * conversions.
 *
 * Semantics are those of Cycles 3.4's SVM kernels (svm_math_util.h,
 * svm_map_range.h, svm_clamp.h, svm_mapping_util.h, the ConvertNode), checked
 * point by point against Blender 3.4 within 1e-4 (tests/blender/, label
 * blender; docs/shader-nodes.md lists the agreement).
 *
 * Every function is pure: no globals, no allocation, thread-safe.  Socket
 * names in the comments are Blender 3.4's input identifiers; a caller passes
 * the socket's value (a linked value or the unlinked default).
 *
 * Enum properties: each enum has explicit values (stable, used in compiled
 * programs) and a parse function taking the Blender RNA enum identifier as
 * written in a graph file's <prop value="..."> (docs/format-graph.md); parse
 * returns 0 and sets *out, or -1 (leaving *out untouched) for an identifier
 * it does not know.
 */
#ifndef SP_RENDER_SHADER_NODE_MATH_H
#define SP_RENDER_SHADER_NODE_MATH_H

#include "render/vecmath.h"

/* ---- Math (ShaderNodeMath, prop "operation", flag "use_clamp") ---------- */

typedef enum sp__svm_math_op {
    SP__SVM_MATH_ADD = 0,
    SP__SVM_MATH_SUBTRACT = 1,
    SP__SVM_MATH_MULTIPLY = 2,
    SP__SVM_MATH_DIVIDE = 3,          /* safe: b == 0 gives 0 */
    SP__SVM_MATH_SINE = 4,
    SP__SVM_MATH_COSINE = 5,
    SP__SVM_MATH_TANGENT = 6,
    SP__SVM_MATH_ARCSINE = 7,         /* safe: |a| > 1 gives 0 */
    SP__SVM_MATH_ARCCOSINE = 8,       /* safe: |a| > 1 gives 0 */
    SP__SVM_MATH_ARCTANGENT = 9,
    SP__SVM_MATH_POWER = 10,          /* safe: a < 0 with non-integer b gives 0 */
    SP__SVM_MATH_LOGARITHM = 11,      /* safe: a <= 0 or b <= 0 gives 0 */
    SP__SVM_MATH_MINIMUM = 12,
    SP__SVM_MATH_MAXIMUM = 13,
    SP__SVM_MATH_ROUND = 14,
    SP__SVM_MATH_LESS_THAN = 15,
    SP__SVM_MATH_GREATER_THAN = 16,
    SP__SVM_MATH_MODULO = 17,         /* safe fmod: b == 0 gives 0 */
    SP__SVM_MATH_ABSOLUTE = 18,
    SP__SVM_MATH_ARCTAN2 = 19,
    SP__SVM_MATH_FLOOR = 20,
    SP__SVM_MATH_CEIL = 21,
    SP__SVM_MATH_FRACT = 22,
    SP__SVM_MATH_SQRT = 23,           /* safe: a < 0 gives 0 */
    SP__SVM_MATH_INVERSE_SQRT = 24,   /* safe: a <= 0 gives 0 */
    SP__SVM_MATH_SIGN = 25,
    SP__SVM_MATH_EXPONENT = 26,
    SP__SVM_MATH_RADIANS = 27,
    SP__SVM_MATH_DEGREES = 28,
    SP__SVM_MATH_SINH = 29,
    SP__SVM_MATH_COSH = 30,
    SP__SVM_MATH_TANH = 31,
    SP__SVM_MATH_TRUNC = 32,
    SP__SVM_MATH_SNAP = 33,
    SP__SVM_MATH_WRAP = 34,
    SP__SVM_MATH_COMPARE = 35,
    SP__SVM_MATH_MULTIPLY_ADD = 36,
    SP__SVM_MATH_PINGPONG = 37,
    SP__SVM_MATH_SMOOTH_MIN = 38,
    SP__SVM_MATH_SMOOTH_MAX = 39
} sp__svm_math_op;

/* "ADD", "SUBTRACT", ..., "SMOOTH_MAX" (Blender 3.4's 40 operations). */
int sp__svm_math_operation_parse(const char *blender_identifier, int *out);

/* The Math node.  a, b, c: the inputs "Value", "Value_001", "Value_002"
 * (c is used by MULTIPLY_ADD, COMPARE, SMOOTH_MIN/MAX, WRAP).  use_clamp
 * non-zero clamps the result to [0, 1]. */
float sp__svm_math(sp__svm_math_op op, float a, float b, float c, int use_clamp);

/* ---- Vector Math (ShaderNodeVectorMath, prop "operation") -------------- */

typedef enum sp__svm_vector_math_op {
    SP__SVM_VMATH_ADD = 0,
    SP__SVM_VMATH_SUBTRACT = 1,
    SP__SVM_VMATH_MULTIPLY = 2,
    SP__SVM_VMATH_DIVIDE = 3,         /* per component, safe (x / 0 = 0) */
    SP__SVM_VMATH_CROSS_PRODUCT = 4,
    SP__SVM_VMATH_PROJECT = 5,        /* a onto b; b == 0 gives 0 */
    SP__SVM_VMATH_REFLECT = 6,        /* a about the normal of b */
    SP__SVM_VMATH_DOT_PRODUCT = 7,    /* output "Value" */
    SP__SVM_VMATH_DISTANCE = 8,       /* output "Value" */
    SP__SVM_VMATH_LENGTH = 9,         /* output "Value" */
    SP__SVM_VMATH_SCALE = 10,         /* a * "Scale" */
    SP__SVM_VMATH_NORMALIZE = 11,     /* safe: 0 gives 0 */
    SP__SVM_VMATH_SNAP = 12,
    SP__SVM_VMATH_FLOOR = 13,
    SP__SVM_VMATH_CEIL = 14,
    SP__SVM_VMATH_MODULO = 15,
    SP__SVM_VMATH_FRACTION = 16,
    SP__SVM_VMATH_ABSOLUTE = 17,
    SP__SVM_VMATH_MINIMUM = 18,
    SP__SVM_VMATH_MAXIMUM = 19,
    SP__SVM_VMATH_WRAP = 20,          /* uses c */
    SP__SVM_VMATH_SINE = 21,
    SP__SVM_VMATH_COSINE = 22,
    SP__SVM_VMATH_TANGENT = 23,
    SP__SVM_VMATH_REFRACT = 24,       /* a through normal b, ior "Scale" */
    SP__SVM_VMATH_FACEFORWARD = 25,   /* a facing away from c relative to b */
    SP__SVM_VMATH_MULTIPLY_ADD = 26   /* a * b + c */
} sp__svm_vector_math_op;

/* "ADD", ..., "TANGENT" (Blender 3.4's 27 operations). */
int sp__svm_vector_math_operation_parse(const char *blender_identifier, int *out);

/* Returns non-zero when op's result is the float output "Value" (DOT_PRODUCT,
 * DISTANCE, LENGTH), zero when it is the vector output "Vector". */
int sp__svm_vector_math_has_value_output(sp__svm_vector_math_op op);

/* The Vector Math node.  a, b, c: "Vector", "Vector_001", "Vector_002";
 * scale: "Scale".  Writes both outputs (Cycles' values: the output an
 * operation does not produce is 0 / (0,0,0)); either pointer may be NULL. */
void sp__svm_vector_math(sp__svm_vector_math_op op, sp__v3 a, sp__v3 b, sp__v3 c, float scale,
                         sp__v3 *out_vector, float *out_value);

/* ---- Map Range (ShaderNodeMapRange, props "interpolation_type",
 *      "data_type", "clamp") ------------------------------------------- */

typedef enum sp__svm_map_range_type {
    SP__SVM_MAP_RANGE_LINEAR = 0,
    SP__SVM_MAP_RANGE_STEPPED = 1,
    SP__SVM_MAP_RANGE_SMOOTHSTEP = 2,
    SP__SVM_MAP_RANGE_SMOOTHERSTEP = 3
} sp__svm_map_range_type;

/* "LINEAR", "STEPPED", "SMOOTHSTEP", "SMOOTHERSTEP". */
int sp__svm_map_range_interpolation_type_parse(const char *blender_identifier, int *out);

typedef enum sp__svm_map_range_data_type {
    SP__SVM_MAP_RANGE_FLOAT = 0,
    SP__SVM_MAP_RANGE_FLOAT_VECTOR = 1
} sp__svm_map_range_data_type;

/* "FLOAT", "FLOAT_VECTOR". */
int sp__svm_map_range_data_type_parse(const char *blender_identifier, int *out);

/* data_type FLOAT: inputs "Value", "From Min", "From Max", "To Min",
 * "To Max", "Steps"; output "Result".  clamp: the node's "clamp" flag (as
 * Cycles applies it: to the result, between To Min and To Max, for LINEAR
 * and STEPPED). */
float sp__svm_map_range(sp__svm_map_range_type type, float value, float from_min, float from_max,
                        float to_min, float to_max, float steps, int clamp);

/* data_type FLOAT_VECTOR: inputs "Vector", "From_Min_FLOAT3",
 * "From_Max_FLOAT3", "To_Min_FLOAT3", "To_Max_FLOAT3", "Steps_FLOAT3";
 * output "Vector".  Component-wise, clamp as above. */
sp__v3 sp__svm_map_range_vector(sp__svm_map_range_type type, sp__v3 vector, sp__v3 from_min,
                                sp__v3 from_max, sp__v3 to_min, sp__v3 to_max, sp__v3 steps,
                                int clamp);

/* ---- Clamp (ShaderNodeClamp, prop "clamp_type") ----------------------- */

typedef enum sp__svm_clamp_type {
    SP__SVM_CLAMP_MINMAX = 0,  /* min(max(value, Min), Max) */
    SP__SVM_CLAMP_RANGE = 1    /* as MINMAX with Min and Max swapped when Min > Max */
} sp__svm_clamp_type;

/* "MINMAX", "RANGE". */
int sp__svm_clamp_type_parse(const char *blender_identifier, int *out);

/* Inputs "Value", "Min", "Max"; output "Result". */
float sp__svm_clamp(sp__svm_clamp_type type, float value, float min, float max);

/* ---- Mapping (ShaderNodeMapping, prop "vector_type") ------------------ */

typedef enum sp__svm_mapping_type {
    SP__SVM_MAPPING_POINT = 0,    /* T R S v */
    SP__SVM_MAPPING_TEXTURE = 1,  /* (T R S)^-1 v */
    SP__SVM_MAPPING_VECTOR = 2,   /* R S v */
    SP__SVM_MAPPING_NORMAL = 3    /* normalize(R (v / S)) */
} sp__svm_mapping_type;

/* "POINT", "TEXTURE", "VECTOR", "NORMAL". */
int sp__svm_mapping_vector_type_parse(const char *blender_identifier, int *out);

/* Inputs "Vector", "Location", "Rotation" (Euler XYZ, radians), "Scale";
 * output "Vector".  (POINT and TEXTURE use Location; VECTOR and NORMAL have no
 * Location socket in Blender: pass anything, it is ignored.) */
sp__v3 sp__svm_mapping(sp__svm_mapping_type type, sp__v3 vector, sp__v3 location, sp__v3 rotation,
                       sp__v3 scale);

/* ---- Implicit socket conversions (Cycles' ConvertNode) ----------------- */

/* Cycles' scene-linear luminance weights (kernel_data.film.rgb_to_y) for
 * Blender 3.4's default OpenColorIO configuration (scene linear = Rec.709). */
#define SP__SVM_RGB_TO_Y_R 0.2126729f
#define SP__SVM_RGB_TO_Y_G 0.7151522f
#define SP__SVM_RGB_TO_Y_B 0.0721750f

/* Colour socket -> float socket: the luminance (also the RGB to BW node). */
float sp__svm_color_to_float(sp__v3 color);
/* Vector socket -> float socket: the average of the components. */
float sp__svm_vector_to_float(sp__v3 vector);
/* Float socket -> colour or vector socket: the value in every component.
 * (Colour <-> vector is the identity on the three components.) */
sp__v3 sp__svm_float_to_v3(float value);

#endif
