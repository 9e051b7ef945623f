/*
 * node_math.c - Math, Vector Math, Map Range, Clamp, Mapping and the implicit
 * socket conversions, with Cycles 3.4's semantics (see node_math.h).
 */
#include "render/shader/node_math.h"
#include "render/shader/ident.h"

#include <float.h>
#include <string.h>

/* ---- identifier tables ------------------------------------------------- */

static const sp__svm_ident math_ops[] = {
    {"ADD", SP__SVM_MATH_ADD},
    {"SUBTRACT", SP__SVM_MATH_SUBTRACT},
    {"MULTIPLY", SP__SVM_MATH_MULTIPLY},
    {"DIVIDE", SP__SVM_MATH_DIVIDE},
    {"MULTIPLY_ADD", SP__SVM_MATH_MULTIPLY_ADD},
    {"POWER", SP__SVM_MATH_POWER},
    {"LOGARITHM", SP__SVM_MATH_LOGARITHM},
    {"SQRT", SP__SVM_MATH_SQRT},
    {"INVERSE_SQRT", SP__SVM_MATH_INVERSE_SQRT},
    {"ABSOLUTE", SP__SVM_MATH_ABSOLUTE},
    {"EXPONENT", SP__SVM_MATH_EXPONENT},
    {"MINIMUM", SP__SVM_MATH_MINIMUM},
    {"MAXIMUM", SP__SVM_MATH_MAXIMUM},
    {"LESS_THAN", SP__SVM_MATH_LESS_THAN},
    {"GREATER_THAN", SP__SVM_MATH_GREATER_THAN},
    {"SIGN", SP__SVM_MATH_SIGN},
    {"COMPARE", SP__SVM_MATH_COMPARE},
    {"SMOOTH_MIN", SP__SVM_MATH_SMOOTH_MIN},
    {"SMOOTH_MAX", SP__SVM_MATH_SMOOTH_MAX},
    {"ROUND", SP__SVM_MATH_ROUND},
    {"FLOOR", SP__SVM_MATH_FLOOR},
    {"CEIL", SP__SVM_MATH_CEIL},
    {"TRUNC", SP__SVM_MATH_TRUNC},
    {"FRACT", SP__SVM_MATH_FRACT},
    {"MODULO", SP__SVM_MATH_MODULO},
    {"WRAP", SP__SVM_MATH_WRAP},
    {"SNAP", SP__SVM_MATH_SNAP},
    {"PINGPONG", SP__SVM_MATH_PINGPONG},
    {"SINE", SP__SVM_MATH_SINE},
    {"COSINE", SP__SVM_MATH_COSINE},
    {"TANGENT", SP__SVM_MATH_TANGENT},
    {"ARCSINE", SP__SVM_MATH_ARCSINE},
    {"ARCCOSINE", SP__SVM_MATH_ARCCOSINE},
    {"ARCTANGENT", SP__SVM_MATH_ARCTANGENT},
    {"ARCTAN2", SP__SVM_MATH_ARCTAN2},
    {"SINH", SP__SVM_MATH_SINH},
    {"COSH", SP__SVM_MATH_COSH},
    {"TANH", SP__SVM_MATH_TANH},
    {"RADIANS", SP__SVM_MATH_RADIANS},
    {"DEGREES", SP__SVM_MATH_DEGREES},
};

int sp__svm_math_operation_parse(const char *id, int *out) { return SP__SVM_IDENT_LOOKUP(math_ops, id, out); }

static const sp__svm_ident vmath_ops[] = {
    {"ADD", SP__SVM_VMATH_ADD},
    {"SUBTRACT", SP__SVM_VMATH_SUBTRACT},
    {"MULTIPLY", SP__SVM_VMATH_MULTIPLY},
    {"DIVIDE", SP__SVM_VMATH_DIVIDE},
    {"MULTIPLY_ADD", SP__SVM_VMATH_MULTIPLY_ADD},
    {"CROSS_PRODUCT", SP__SVM_VMATH_CROSS_PRODUCT},
    {"PROJECT", SP__SVM_VMATH_PROJECT},
    {"REFLECT", SP__SVM_VMATH_REFLECT},
    {"REFRACT", SP__SVM_VMATH_REFRACT},
    {"FACEFORWARD", SP__SVM_VMATH_FACEFORWARD},
    {"DOT_PRODUCT", SP__SVM_VMATH_DOT_PRODUCT},
    {"DISTANCE", SP__SVM_VMATH_DISTANCE},
    {"LENGTH", SP__SVM_VMATH_LENGTH},
    {"SCALE", SP__SVM_VMATH_SCALE},
    {"NORMALIZE", SP__SVM_VMATH_NORMALIZE},
    {"ABSOLUTE", SP__SVM_VMATH_ABSOLUTE},
    {"MINIMUM", SP__SVM_VMATH_MINIMUM},
    {"MAXIMUM", SP__SVM_VMATH_MAXIMUM},
    {"FLOOR", SP__SVM_VMATH_FLOOR},
    {"CEIL", SP__SVM_VMATH_CEIL},
    {"FRACTION", SP__SVM_VMATH_FRACTION},
    {"MODULO", SP__SVM_VMATH_MODULO},
    {"WRAP", SP__SVM_VMATH_WRAP},
    {"SNAP", SP__SVM_VMATH_SNAP},
    {"SINE", SP__SVM_VMATH_SINE},
    {"COSINE", SP__SVM_VMATH_COSINE},
    {"TANGENT", SP__SVM_VMATH_TANGENT},
};

int sp__svm_vector_math_operation_parse(const char *id, int *out)
{
    return SP__SVM_IDENT_LOOKUP(vmath_ops, id, out);
}

static const sp__svm_ident map_range_types[] = {
    {"LINEAR", SP__SVM_MAP_RANGE_LINEAR},
    {"STEPPED", SP__SVM_MAP_RANGE_STEPPED},
    {"SMOOTHSTEP", SP__SVM_MAP_RANGE_SMOOTHSTEP},
    {"SMOOTHERSTEP", SP__SVM_MAP_RANGE_SMOOTHERSTEP},
};

int sp__svm_map_range_interpolation_type_parse(const char *id, int *out)
{
    return SP__SVM_IDENT_LOOKUP(map_range_types, id, out);
}

static const sp__svm_ident map_range_data[] = {
    {"FLOAT", SP__SVM_MAP_RANGE_FLOAT},
    {"FLOAT_VECTOR", SP__SVM_MAP_RANGE_FLOAT_VECTOR},
};

int sp__svm_map_range_data_type_parse(const char *id, int *out)
{
    return SP__SVM_IDENT_LOOKUP(map_range_data, id, out);
}

static const sp__svm_ident clamp_types[] = {
    {"MINMAX", SP__SVM_CLAMP_MINMAX},
    {"RANGE", SP__SVM_CLAMP_RANGE},
};

int sp__svm_clamp_type_parse(const char *id, int *out) { return SP__SVM_IDENT_LOOKUP(clamp_types, id, out); }

static const sp__svm_ident mapping_types[] = {
    {"POINT", SP__SVM_MAPPING_POINT},
    {"TEXTURE", SP__SVM_MAPPING_TEXTURE},
    {"VECTOR", SP__SVM_MAPPING_VECTOR},
    {"NORMAL", SP__SVM_MAPPING_NORMAL},
};

int sp__svm_mapping_vector_type_parse(const char *id, int *out)
{
    return SP__SVM_IDENT_LOOKUP(mapping_types, id, out);
}

/* ---- scalar helpers (Cycles' "safe" conventions) ------------------------ */

/* Cycles' float min/max on the CPU: a plain comparison. */
static float fmin_c(float a, float b) { return (a < b) ? a : b; }
static float fmax_c(float a, float b) { return (a > b) ? a : b; }
static float clampf(float x, float lo, float hi) { return fmin_c(fmax_c(x, lo), hi); }
static float saturatef(float x) { return clampf(x, 0.0f, 1.0f); }

static float safe_divide(float a, float b) { return (b != 0.0f) ? a / b : 0.0f; }

static float safe_modulo(float a, float b) { return (b != 0.0f) ? fmodf(a, b) : 0.0f; }

static float safe_powf(float a, float b)
{
    /* A negative base with a non-integer exponent has no real power. */
    if (a < 0.0f && b != (float)(int)b)
        return 0.0f;
    return powf(a, b);
}

static float safe_logf(float a, float b)
{
    if (a <= 0.0f || b <= 0.0f)
        return 0.0f;
    return safe_divide(logf(a), logf(b));
}

static float safe_sqrtf(float a) { return sqrtf(fmax_c(a, 0.0f)); }

static float inverse_sqrtf(float a) { return (a > 0.0f) ? 1.0f / sqrtf(a) : 0.0f; }

static float safe_asinf(float a) { return asinf(clampf(a, -1.0f, 1.0f)); }

static float safe_acosf(float a) { return acosf(clampf(a, -1.0f, 1.0f)); }

static float sign_of(float a)
{
    if (a == 0.0f)
        return 0.0f;
    return (a < 0.0f) ? -1.0f : 1.0f;
}

static float fractf(float a) { return a - floorf(a); }

/* value wrapped into [min, max) (Cycles' argument order: value, max, min). */
static float wrapf(float value, float max, float min)
{
    float range = max - min;
    return (range != 0.0f) ? value - range * floorf((value - min) / range) : min;
}

static float pingpongf(float a, float b)
{
    return (b != 0.0f) ? fabsf(fractf((a - b) / (b * 2.0f)) * b * 2.0f - b) : 0.0f;
}

/* Polynomial smooth minimum of radius k. */
static float smoothminf(float a, float b, float k)
{
    if (k != 0.0f) {
        float h = fmax_c(k - fabsf(a - b), 0.0f) / k;
        return fminf(a, b) - h * h * h * k * (1.0f / 6.0f);
    }
    return fminf(a, b);
}

/* ---- Math ---------------------------------------------------------------- */

static float math_op(sp__svm_math_op op, float a, float b, float c)
{
    switch (op) {
    case SP__SVM_MATH_ADD: return a + b;
    case SP__SVM_MATH_SUBTRACT: return a - b;
    case SP__SVM_MATH_MULTIPLY: return a * b;
    case SP__SVM_MATH_DIVIDE: return safe_divide(a, b);
    case SP__SVM_MATH_POWER: return safe_powf(a, b);
    case SP__SVM_MATH_LOGARITHM: return safe_logf(a, b);
    case SP__SVM_MATH_SQRT: return safe_sqrtf(a);
    case SP__SVM_MATH_INVERSE_SQRT: return inverse_sqrtf(a);
    case SP__SVM_MATH_ABSOLUTE: return fabsf(a);
    case SP__SVM_MATH_RADIANS: return a * (SP__PI / 180.0f);
    case SP__SVM_MATH_DEGREES: return a * (180.0f / SP__PI);
    case SP__SVM_MATH_MINIMUM: return fminf(a, b);
    case SP__SVM_MATH_MAXIMUM: return fmaxf(a, b);
    case SP__SVM_MATH_LESS_THAN: return (a < b) ? 1.0f : 0.0f;
    case SP__SVM_MATH_GREATER_THAN: return (a > b) ? 1.0f : 0.0f;
    case SP__SVM_MATH_ROUND: return floorf(a + 0.5f);
    case SP__SVM_MATH_FLOOR: return floorf(a);
    case SP__SVM_MATH_CEIL: return ceilf(a);
    case SP__SVM_MATH_FRACT: return fractf(a);
    case SP__SVM_MATH_MODULO: return safe_modulo(a, b);
    case SP__SVM_MATH_TRUNC: return (a >= 0.0f) ? floorf(a) : ceilf(a);
    case SP__SVM_MATH_SNAP: return floorf(safe_divide(a, b)) * b;
    case SP__SVM_MATH_WRAP: return wrapf(a, b, c);
    case SP__SVM_MATH_PINGPONG: return pingpongf(a, b);
    case SP__SVM_MATH_SINE: return sinf(a);
    case SP__SVM_MATH_COSINE: return cosf(a);
    case SP__SVM_MATH_TANGENT: return tanf(a);
    case SP__SVM_MATH_SINH: return sinhf(a);
    case SP__SVM_MATH_COSH: return coshf(a);
    case SP__SVM_MATH_TANH: return tanhf(a);
    case SP__SVM_MATH_ARCSINE: return safe_asinf(a);
    case SP__SVM_MATH_ARCCOSINE: return safe_acosf(a);
    case SP__SVM_MATH_ARCTANGENT: return atanf(a);
    case SP__SVM_MATH_ARCTAN2: return atan2f(a, b);
    case SP__SVM_MATH_SIGN: return sign_of(a);
    case SP__SVM_MATH_EXPONENT: return expf(a);
    case SP__SVM_MATH_COMPARE:
        return (a == b || fabsf(a - b) <= fmaxf(c, FLT_EPSILON)) ? 1.0f : 0.0f;
    case SP__SVM_MATH_MULTIPLY_ADD:
        /* fused, as Cycles' CPU kernel computes it on FMA hardware */
        return fmaf(a, b, c);
    case SP__SVM_MATH_SMOOTH_MIN: return smoothminf(a, b, c);
    case SP__SVM_MATH_SMOOTH_MAX: return -smoothminf(-a, -b, c);
    }
    return 0.0f;
}

float sp__svm_math(sp__svm_math_op op, float a, float b, float c, int use_clamp)
{
    float r = math_op(op, a, b, c);
    return use_clamp ? saturatef(r) : r;
}

/* ---- Vector Math --------------------------------------------------------- */

static sp__v3 v3(float x, float y, float z) { return sp__v3_make(x, y, z); }

static sp__v3 v3_safe_divide(sp__v3 a, sp__v3 b)
{
    return v3(safe_divide(a.x, b.x), safe_divide(a.y, b.y), safe_divide(a.z, b.z));
}

static sp__v3 v3_floor(sp__v3 a) { return v3(floorf(a.x), floorf(a.y), floorf(a.z)); }

static sp__v3 v3_safe_normalize(sp__v3 a)
{
    float l = sp__v3_length(a);
    return (l != 0.0f) ? sp__v3_scale(a, 1.0f / l) : a;
}

/* Unit vector without a zero test (Cycles' normalize: 0 gives NaN). */
static sp__v3 v3_normalize_raw(sp__v3 a) { return sp__v3_scale(a, 1.0f / sp__v3_length(a)); }

int sp__svm_vector_math_has_value_output(sp__svm_vector_math_op op)
{
    return op == SP__SVM_VMATH_DOT_PRODUCT || op == SP__SVM_VMATH_DISTANCE ||
           op == SP__SVM_VMATH_LENGTH;
}

void sp__svm_vector_math(sp__svm_vector_math_op op, sp__v3 a, sp__v3 b, sp__v3 c, float scale,
                         sp__v3 *out_vector, float *out_value)
{
    sp__v3 v = v3(0.0f, 0.0f, 0.0f);
    float f = 0.0f;
    switch (op) {
    case SP__SVM_VMATH_ADD: v = sp__v3_add(a, b); break;
    case SP__SVM_VMATH_SUBTRACT: v = sp__v3_sub(a, b); break;
    case SP__SVM_VMATH_MULTIPLY: v = sp__v3_mul(a, b); break;
    case SP__SVM_VMATH_DIVIDE: v = v3_safe_divide(a, b); break;
    case SP__SVM_VMATH_CROSS_PRODUCT: v = sp__v3_cross(a, b); break;
    case SP__SVM_VMATH_PROJECT: {
        float len2 = sp__v3_dot(b, b);
        v = (len2 != 0.0f) ? sp__v3_scale(b, sp__v3_dot(a, b) / len2) : v3(0.0f, 0.0f, 0.0f);
        break;
    }
    case SP__SVM_VMATH_REFLECT: {
        sp__v3 n = v3_normalize_raw(b);
        v = sp__v3_sub(a, sp__v3_scale(n, 2.0f * sp__v3_dot(a, n)));
        break;
    }
    case SP__SVM_VMATH_REFRACT: {
        /* incident a, normal normalize(b) (b = 0 gives NaN, as in Cycles),
         * ratio of indices "Scale" */
        sp__v3 n = v3_normalize_raw(b);
        float eta = scale;
        float d = sp__v3_dot(n, a);
        float k = 1.0f - eta * eta * (1.0f - d * d);
        if (k < 0.0f)
            v = v3(0.0f, 0.0f, 0.0f);
        else
            v = sp__v3_sub(sp__v3_scale(a, eta), sp__v3_scale(n, eta * d + sqrtf(k)));
        break;
    }
    case SP__SVM_VMATH_FACEFORWARD:
        /* a if the reference c faces against the incident b, else -a */
        v = (sp__v3_dot(c, b) < 0.0f) ? a : sp__v3_neg(a);
        break;
    case SP__SVM_VMATH_MULTIPLY_ADD: v = sp__v3_add(sp__v3_mul(a, b), c); break;
    case SP__SVM_VMATH_DOT_PRODUCT: f = sp__v3_dot(a, b); break;
    case SP__SVM_VMATH_DISTANCE: f = sp__v3_length(sp__v3_sub(a, b)); break;
    case SP__SVM_VMATH_LENGTH: f = sp__v3_length(a); break;
    case SP__SVM_VMATH_SCALE: v = sp__v3_scale(a, scale); break;
    case SP__SVM_VMATH_NORMALIZE: v = v3_safe_normalize(a); break;
    case SP__SVM_VMATH_SNAP: v = sp__v3_mul(v3_floor(v3_safe_divide(a, b)), b); break;
    case SP__SVM_VMATH_FLOOR: v = v3_floor(a); break;
    case SP__SVM_VMATH_CEIL: v = v3(ceilf(a.x), ceilf(a.y), ceilf(a.z)); break;
    case SP__SVM_VMATH_MODULO:
        v = v3(safe_modulo(a.x, b.x), safe_modulo(a.y, b.y), safe_modulo(a.z, b.z));
        break;
    case SP__SVM_VMATH_WRAP:
        v = v3(wrapf(a.x, b.x, c.x), wrapf(a.y, b.y, c.y), wrapf(a.z, b.z, c.z));
        break;
    case SP__SVM_VMATH_FRACTION: v = sp__v3_sub(a, v3_floor(a)); break;
    case SP__SVM_VMATH_ABSOLUTE: v = v3(fabsf(a.x), fabsf(a.y), fabsf(a.z)); break;
    case SP__SVM_VMATH_MINIMUM: v = v3(fmin_c(a.x, b.x), fmin_c(a.y, b.y), fmin_c(a.z, b.z)); break;
    case SP__SVM_VMATH_MAXIMUM: v = v3(fmax_c(a.x, b.x), fmax_c(a.y, b.y), fmax_c(a.z, b.z)); break;
    case SP__SVM_VMATH_SINE: v = v3(sinf(a.x), sinf(a.y), sinf(a.z)); break;
    case SP__SVM_VMATH_COSINE: v = v3(cosf(a.x), cosf(a.y), cosf(a.z)); break;
    case SP__SVM_VMATH_TANGENT: v = v3(tanf(a.x), tanf(a.y), tanf(a.z)); break;
    }
    if (out_vector)
        *out_vector = v;
    if (out_value)
        *out_value = f;
}

/* ---- Map Range ----------------------------------------------------------- */

static float smoothstepf(float edge0, float edge1, float x)
{
    if (x < edge0)
        return 0.0f;
    if (x >= edge1)
        return 1.0f;
    float t = (x - edge0) / (edge1 - edge0);
    return (3.0f - 2.0f * t) * (t * t);
}

static float smootherstepf(float edge0, float edge1, float x)
{
    x = clampf(safe_divide(x - edge0, edge1 - edge0), 0.0f, 1.0f);
    return x * x * x * (x * (x * 6.0f - 15.0f) + 10.0f);
}

/* Cycles' Clamp node of type RANGE, put after Map Range when "clamp" is on. */
static float clamp_range(float value, float a, float b)
{
    return (a > b) ? clampf(value, b, a) : clampf(value, a, b);
}

float sp__svm_map_range(sp__svm_map_range_type type, float value, float from_min, float from_max,
                        float to_min, float to_max, float steps, int clamp)
{
    float result = 0.0f;
    if (from_max != from_min) {
        float factor = value;
        switch (type) {
        case SP__SVM_MAP_RANGE_LINEAR:
            factor = (value - from_min) / (from_max - from_min);
            break;
        case SP__SVM_MAP_RANGE_STEPPED:
            factor = (value - from_min) / (from_max - from_min);
            factor = (steps > 0.0f) ? floorf(factor * (steps + 1.0f)) / steps : 0.0f;
            break;
        case SP__SVM_MAP_RANGE_SMOOTHSTEP:
            factor = (from_min > from_max) ? 1.0f - smoothstepf(from_max, from_min, value)
                                           : smoothstepf(from_min, from_max, value);
            break;
        case SP__SVM_MAP_RANGE_SMOOTHERSTEP:
            factor = (from_min > from_max) ? 1.0f - smootherstepf(from_max, from_min, value)
                                           : smootherstepf(from_min, from_max, value);
            break;
        }
        result = to_min + factor * (to_max - to_min);
    }
    if (clamp && (type == SP__SVM_MAP_RANGE_LINEAR || type == SP__SVM_MAP_RANGE_STEPPED))
        result = clamp_range(result, to_min, to_max);
    return result;
}

static float map_range_vector_component(sp__svm_map_range_type type, float value, float from_min,
                                        float from_max, float to_min, float to_max, float steps,
                                        int clamp)
{
    float factor = safe_divide(value - from_min, from_max - from_min);
    switch (type) {
    case SP__SVM_MAP_RANGE_LINEAR:
        break;
    case SP__SVM_MAP_RANGE_STEPPED:
        factor = (steps > 0.0f) ? floorf(factor * (steps + 1.0f)) / steps : 0.0f;
        break;
    case SP__SVM_MAP_RANGE_SMOOTHSTEP:
        factor = saturatef(factor);
        factor = (3.0f - 2.0f * factor) * (factor * factor);
        break;
    case SP__SVM_MAP_RANGE_SMOOTHERSTEP:
        factor = saturatef(factor);
        factor = factor * factor * factor * (factor * (factor * 6.0f - 15.0f) + 10.0f);
        break;
    }
    float result = to_min + factor * (to_max - to_min);
    if (clamp && (type == SP__SVM_MAP_RANGE_LINEAR || type == SP__SVM_MAP_RANGE_STEPPED))
        result = clamp_range(result, to_min, to_max);
    return result;
}

sp__v3 sp__svm_map_range_vector(sp__svm_map_range_type type, sp__v3 vector, sp__v3 from_min,
                                sp__v3 from_max, sp__v3 to_min, sp__v3 to_max, sp__v3 steps,
                                int clamp)
{
    return v3(map_range_vector_component(type, vector.x, from_min.x, from_max.x, to_min.x,
                                         to_max.x, steps.x, clamp),
              map_range_vector_component(type, vector.y, from_min.y, from_max.y, to_min.y,
                                         to_max.y, steps.y, clamp),
              map_range_vector_component(type, vector.z, from_min.z, from_max.z, to_min.z,
                                         to_max.z, steps.z, clamp));
}

/* ---- Clamp --------------------------------------------------------------- */

float sp__svm_clamp(sp__svm_clamp_type type, float value, float min, float max)
{
    if (type == SP__SVM_CLAMP_RANGE && min > max)
        return clampf(value, max, min);
    return clampf(value, min, max);
}

/* ---- Mapping ------------------------------------------------------------- */

/* Rows of the rotation Rz(z) Ry(y) Rx(x) (Euler XYZ). */
static void euler_rows(sp__v3 e, sp__v3 rows[3])
{
    float cx = cosf(e.x), cy = cosf(e.y), cz = cosf(e.z);
    float sx = sinf(e.x), sy = sinf(e.y), sz = sinf(e.z);
    rows[0] = v3(cy * cz, sy * sx * cz - cx * sz, sy * cx * cz + sx * sz);
    rows[1] = v3(cy * sz, sy * sx * sz + cx * cz, sy * cx * sz - sx * cz);
    rows[2] = v3(-sy, cy * sx, cy * cx);
}

static sp__v3 rotate(const sp__v3 rows[3], sp__v3 v)
{
    return v3(sp__v3_dot(rows[0], v), sp__v3_dot(rows[1], v), sp__v3_dot(rows[2], v));
}

static sp__v3 rotate_transposed(const sp__v3 rows[3], sp__v3 v)
{
    return sp__v3_add(sp__v3_add(sp__v3_scale(rows[0], v.x), sp__v3_scale(rows[1], v.y)),
                      sp__v3_scale(rows[2], v.z));
}

sp__v3 sp__svm_mapping(sp__svm_mapping_type type, sp__v3 vector, sp__v3 location, sp__v3 rotation,
                       sp__v3 scale)
{
    sp__v3 rows[3];
    euler_rows(rotation, rows);
    switch (type) {
    case SP__SVM_MAPPING_POINT:
        return sp__v3_add(rotate(rows, sp__v3_mul(vector, scale)), location);
    case SP__SVM_MAPPING_TEXTURE:
        return v3_safe_divide(rotate_transposed(rows, sp__v3_sub(vector, location)), scale);
    case SP__SVM_MAPPING_VECTOR:
        return rotate(rows, sp__v3_mul(vector, scale));
    case SP__SVM_MAPPING_NORMAL:
        return v3_safe_normalize(rotate(rows, v3_safe_divide(vector, scale)));
    }
    return v3(0.0f, 0.0f, 0.0f);
}

/* ---- implicit conversions ------------------------------------------------ */

float sp__svm_color_to_float(sp__v3 c)
{
    return SP__SVM_RGB_TO_Y_R * c.x + SP__SVM_RGB_TO_Y_G * c.y + SP__SVM_RGB_TO_Y_B * c.z;
}

float sp__svm_vector_to_float(sp__v3 v) { return (v.x + v.y + v.z) * (1.0f / 3.0f); }

sp__v3 sp__svm_float_to_v3(float value) { return v3(value, value, value); }
