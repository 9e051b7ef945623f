/*
 * node_color.c - colour nodes with Cycles 3.4's semantics and Blender's
 * colour band evaluation (see node_color.h).
 */
#include "render/shader/node_color.h"
#include "render/shader/ident.h"

#include <float.h>
#include <stdlib.h>
#include <string.h>

/* ---- identifier tables ------------------------------------------------- */

static const sp__svm_ident blend_types[] = {
    {"MIX", SP__SVM_MIX_MIX},
    {"DARKEN", SP__SVM_MIX_DARKEN},
    {"MULTIPLY", SP__SVM_MIX_MULTIPLY},
    {"BURN", SP__SVM_MIX_BURN},
    {"LIGHTEN", SP__SVM_MIX_LIGHTEN},
    {"SCREEN", SP__SVM_MIX_SCREEN},
    {"DODGE", SP__SVM_MIX_DODGE},
    {"ADD", SP__SVM_MIX_ADD},
    {"OVERLAY", SP__SVM_MIX_OVERLAY},
    {"SOFT_LIGHT", SP__SVM_MIX_SOFT_LIGHT},
    {"LINEAR_LIGHT", SP__SVM_MIX_LINEAR_LIGHT},
    {"DIFFERENCE", SP__SVM_MIX_DIFFERENCE},
    {"SUBTRACT", SP__SVM_MIX_SUBTRACT},
    {"DIVIDE", SP__SVM_MIX_DIVIDE},
    {"HUE", SP__SVM_MIX_HUE},
    {"SATURATION", SP__SVM_MIX_SATURATION},
    {"COLOR", SP__SVM_MIX_COLOR},
    {"VALUE", SP__SVM_MIX_VALUE},
};

int sp__svm_mix_blend_type_parse(const char *id, int *out) { return SP__SVM_IDENT_LOOKUP(blend_types, id, out); }

static const sp__svm_ident mix_data_types[] = {
    {"FLOAT", SP__SVM_MIX_DATA_FLOAT},
    {"VECTOR", SP__SVM_MIX_DATA_VECTOR},
    {"RGBA", SP__SVM_MIX_DATA_RGBA},
};

int sp__svm_mix_data_type_parse(const char *id, int *out)
{
    return SP__SVM_IDENT_LOOKUP(mix_data_types, id, out);
}

static const sp__svm_ident mix_factor_modes[] = {
    {"UNIFORM", SP__SVM_MIX_FACTOR_UNIFORM},
    {"NON_UNIFORM", SP__SVM_MIX_FACTOR_NON_UNIFORM},
};

int sp__svm_mix_factor_mode_parse(const char *id, int *out)
{
    return SP__SVM_IDENT_LOOKUP(mix_factor_modes, id, out);
}

static const sp__svm_ident ramp_interpolations[] = {
    {"EASE", SP__SVM_RAMP_EASE},
    {"CARDINAL", SP__SVM_RAMP_CARDINAL},
    {"LINEAR", SP__SVM_RAMP_LINEAR},
    {"B_SPLINE", SP__SVM_RAMP_B_SPLINE},
    {"CONSTANT", SP__SVM_RAMP_CONSTANT},
};

int sp__svm_ramp_interpolation_parse(const char *id, int *out)
{
    return SP__SVM_IDENT_LOOKUP(ramp_interpolations, id, out);
}

static const sp__svm_ident ramp_color_modes[] = {
    {"RGB", SP__SVM_RAMP_COLOR_RGB},
    {"HSV", SP__SVM_RAMP_COLOR_HSV},
    {"HSL", SP__SVM_RAMP_COLOR_HSL},
};

int sp__svm_ramp_color_mode_parse(const char *id, int *out)
{
    return SP__SVM_IDENT_LOOKUP(ramp_color_modes, id, out);
}

static const sp__svm_ident ramp_hue_modes[] = {
    {"NEAR", SP__SVM_RAMP_HUE_NEAR},
    {"FAR", SP__SVM_RAMP_HUE_FAR},
    {"CW", SP__SVM_RAMP_HUE_CW},
    {"CCW", SP__SVM_RAMP_HUE_CCW},
};

int sp__svm_ramp_hue_interpolation_parse(const char *id, int *out)
{
    return SP__SVM_IDENT_LOOKUP(ramp_hue_modes, id, out);
}

static const sp__svm_ident curve_extends[] = {
    {"HORIZONTAL", 0},
    {"EXTRAPOLATED", 1},
};

int sp__svm_curve_extend_parse(const char *id, int *out) { return SP__SVM_IDENT_LOOKUP(curve_extends, id, out); }

static const sp__svm_ident color_modes[] = {
    {"RGB", SP__SVM_COLOR_MODE_RGB},
    {"HSV", SP__SVM_COLOR_MODE_HSV},
    {"HSL", SP__SVM_COLOR_MODE_HSL},
};

int sp__svm_color_mode_parse(const char *id, int *out) { return SP__SVM_IDENT_LOOKUP(color_modes, id, out); }

/* ---- helpers ------------------------------------------------------------- */

static sp__v3 v3(float x, float y, float z) { return sp__v3_make(x, y, z); }
static float fmin_c(float a, float b) { return (a < b) ? a : b; }
static float fmax_c(float a, float b) { return (a > b) ? a : b; }
static float clampf(float x, float lo, float hi) { return fmin_c(fmax_c(x, lo), hi); }
static float saturatef(float x) { return clampf(x, 0.0f, 1.0f); }
static sp__v3 v3_saturate(sp__v3 c) { return v3(saturatef(c.x), saturatef(c.y), saturatef(c.z)); }
static sp__v3 v3_max0(sp__v3 c) { return v3(fmax_c(c.x, 0.0f), fmax_c(c.y, 0.0f), fmax_c(c.z, 0.0f)); }
/* a + t (b - a), in this order (Cycles' interp: with |a| >> |b| the result
 * at t = 1 is b only up to a's rounding, and Blender shows that). */
static sp__v3 interp(sp__v3 a, sp__v3 b, float t)
{
    return sp__v3_add(a, sp__v3_scale(sp__v3_sub(b, a), t));
}

/* ---- Cycles' HSV / HSL (util/color.h semantics) ------------------------- */

sp__v3 sp__svm_rgb_to_hsv(sp__v3 rgb)
{
    float cmax = fmaxf(rgb.x, fmaxf(rgb.y, rgb.z));
    float cmin = fmin_c(rgb.x, fmin_c(rgb.y, rgb.z));
    float cdelta = cmax - cmin;
    float h = 0.0f, s = 0.0f, v = cmax;
    if (cmax != 0.0f)
        s = cdelta / cmax;
    if (s != 0.0f) {
        float cr = (cmax - rgb.x) / cdelta;
        float cg = (cmax - rgb.y) / cdelta;
        float cb = (cmax - rgb.z) / cdelta;
        if (rgb.x == cmax)
            h = cb - cg;
        else if (rgb.y == cmax)
            h = 2.0f + cr - cb;
        else
            h = 4.0f + cg - cr;
        h /= 6.0f;
        if (h < 0.0f)
            h += 1.0f;
    }
    return v3(h, s, v);
}

sp__v3 sp__svm_hsv_to_rgb(sp__v3 hsv)
{
    float h = hsv.x, s = hsv.y, v = hsv.z;
    if (s == 0.0f)
        return v3(v, v, v);
    if (h == 1.0f)
        h = 0.0f;
    h *= 6.0f;
    float i = floorf(h);
    float f = h - i;
    float p = v * (1.0f - s);
    float q = v * (1.0f - s * f);
    float t = v * (1.0f - s * (1.0f - f));
    if (i == 0.0f)
        return v3(v, t, p);
    if (i == 1.0f)
        return v3(q, v, p);
    if (i == 2.0f)
        return v3(p, v, t);
    if (i == 3.0f)
        return v3(p, q, v);
    if (i == 4.0f)
        return v3(t, p, v);
    return v3(v, p, q);
}

sp__v3 sp__svm_rgb_to_hsl(sp__v3 rgb)
{
    float cmax = fmaxf(rgb.x, fmaxf(rgb.y, rgb.z));
    float cmin = fmin_c(rgb.x, fmin_c(rgb.y, rgb.z));
    float h, s, l = fmin_c(1.0f, (cmax + cmin) / 2.0f);
    if (cmax == cmin) {
        h = s = 0.0f;
    }
    else {
        float d = cmax - cmin;
        s = (l > 0.5f) ? d / (2.0f - cmax - cmin) : d / (cmax + cmin);
        if (cmax == rgb.x)
            h = (rgb.y - rgb.z) / d + (rgb.y < rgb.z ? 6.0f : 0.0f);
        else if (cmax == rgb.y)
            h = (rgb.z - rgb.x) / d + 2.0f;
        else
            h = (rgb.x - rgb.y) / d + 4.0f;
    }
    h /= 6.0f;
    return v3(h, s, l);
}

sp__v3 sp__svm_hsl_to_rgb(sp__v3 hsl)
{
    float h = hsl.x, s = hsl.y, l = hsl.z;
    float nr = clampf(fabsf(h * 6.0f - 3.0f) - 1.0f, 0.0f, 1.0f);
    float ng = clampf(2.0f - fabsf(h * 6.0f - 2.0f), 0.0f, 1.0f);
    float nb = clampf(2.0f - fabsf(h * 6.0f - 4.0f), 0.0f, 1.0f);
    float chroma = (1.0f - fabsf(2.0f * l - 1.0f)) * s;
    return v3((nr - 0.5f) * chroma + l, (ng - 0.5f) * chroma + l, (nb - 0.5f) * chroma + l);
}

/* ---- Mix ----------------------------------------------------------------- */

static float overlay1(float t, float a, float b)
{
    float tm = 1.0f - t;
    if (a < 0.5f)
        return a * (tm + 2.0f * t * b);
    return 1.0f - (tm + 2.0f * t * (1.0f - b)) * (1.0f - a);
}

static float divide1(float t, float a, float b)
{
    return (b != 0.0f) ? (1.0f - t) * a + t * a / b : a;
}

static float dodge1(float t, float a, float b)
{
    if (a == 0.0f)
        return a;
    float tmp = 1.0f - t * b;
    if (tmp <= 0.0f)
        return 1.0f;
    tmp = a / tmp;
    return (tmp > 1.0f) ? 1.0f : tmp;
}

static float burn1(float t, float a, float b)
{
    float tmp = (1.0f - t) + t * b;
    if (tmp <= 0.0f)
        return 0.0f;
    tmp = 1.0f - (1.0f - a) / tmp;
    if (tmp < 0.0f)
        return 0.0f;
    if (tmp > 1.0f)
        return 1.0f;
    return tmp;
}

static sp__v3 mix_blend(sp__svm_mix_blend blend, float t, sp__v3 a, sp__v3 b)
{
    const sp__v3 one = v3(1.0f, 1.0f, 1.0f);
    switch (blend) {
    case SP__SVM_MIX_MIX:
        return interp(a, b, t);
    case SP__SVM_MIX_ADD:
        return interp(a, sp__v3_add(a, b), t);
    case SP__SVM_MIX_MULTIPLY:
        return interp(a, sp__v3_mul(a, b), t);
    case SP__SVM_MIX_SUBTRACT:
        return interp(a, sp__v3_sub(a, b), t);
    case SP__SVM_MIX_SCREEN: {
        float tm = 1.0f - t;
        sp__v3 k = sp__v3_add(v3(tm, tm, tm), sp__v3_scale(sp__v3_sub(one, b), t));
        return sp__v3_sub(one, sp__v3_mul(k, sp__v3_sub(one, a)));
    }
    case SP__SVM_MIX_DIVIDE:
        return v3(divide1(t, a.x, b.x), divide1(t, a.y, b.y), divide1(t, a.z, b.z));
    case SP__SVM_MIX_DIFFERENCE: {
        sp__v3 d = sp__v3_sub(a, b);
        return interp(a, v3(fabsf(d.x), fabsf(d.y), fabsf(d.z)), t);
    }
    case SP__SVM_MIX_DARKEN:
        return interp(a, v3(fmin_c(a.x, b.x), fmin_c(a.y, b.y), fmin_c(a.z, b.z)), t);
    case SP__SVM_MIX_LIGHTEN:
        return interp(a, v3(fmax_c(a.x, b.x), fmax_c(a.y, b.y), fmax_c(a.z, b.z)), t);
    case SP__SVM_MIX_OVERLAY:
        return v3(overlay1(t, a.x, b.x), overlay1(t, a.y, b.y), overlay1(t, a.z, b.z));
    case SP__SVM_MIX_DODGE:
        return v3(dodge1(t, a.x, b.x), dodge1(t, a.y, b.y), dodge1(t, a.z, b.z));
    case SP__SVM_MIX_BURN:
        return v3(burn1(t, a.x, b.x), burn1(t, a.y, b.y), burn1(t, a.z, b.z));
    case SP__SVM_MIX_HUE: {
        sp__v3 hsv2 = sp__svm_rgb_to_hsv(b);
        if (hsv2.y == 0.0f)
            return a;
        sp__v3 hsv = sp__svm_rgb_to_hsv(a);
        hsv.x = hsv2.x;
        return interp(a, sp__svm_hsv_to_rgb(hsv), t);
    }
    case SP__SVM_MIX_SATURATION: {
        sp__v3 hsv = sp__svm_rgb_to_hsv(a);
        if (hsv.y == 0.0f)
            return a;
        sp__v3 hsv2 = sp__svm_rgb_to_hsv(b);
        hsv.y = (1.0f - t) * hsv.y + t * hsv2.y;
        return sp__svm_hsv_to_rgb(hsv);
    }
    case SP__SVM_MIX_VALUE: {
        sp__v3 hsv = sp__svm_rgb_to_hsv(a);
        sp__v3 hsv2 = sp__svm_rgb_to_hsv(b);
        hsv.z = (1.0f - t) * hsv.z + t * hsv2.z;
        return sp__svm_hsv_to_rgb(hsv);
    }
    case SP__SVM_MIX_COLOR: {
        sp__v3 hsv2 = sp__svm_rgb_to_hsv(b);
        if (hsv2.y == 0.0f)
            return a;
        sp__v3 hsv = sp__svm_rgb_to_hsv(a);
        hsv.x = hsv2.x;
        hsv.y = hsv2.y;
        return interp(a, sp__svm_hsv_to_rgb(hsv), t);
    }
    case SP__SVM_MIX_SOFT_LIGHT: {
        float tm = 1.0f - t;
        sp__v3 scr = sp__v3_sub(one, sp__v3_mul(sp__v3_sub(one, b), sp__v3_sub(one, a)));
        sp__v3 soft = sp__v3_add(sp__v3_mul(sp__v3_mul(sp__v3_sub(one, a), b), a),
                                 sp__v3_mul(a, scr));
        return sp__v3_add(sp__v3_scale(a, tm), sp__v3_scale(soft, t));
    }
    case SP__SVM_MIX_LINEAR_LIGHT:
        return sp__v3_add(a, sp__v3_scale(sp__v3_sub(sp__v3_scale(b, 2.0f), one), t));
    }
    return v3(0.0f, 0.0f, 0.0f);
}

sp__v3 sp__svm_mix_color(sp__svm_mix_blend blend, float fac, sp__v3 a, sp__v3 b, int clamp_factor,
                         int clamp_result)
{
    float t = clamp_factor ? saturatef(fac) : fac;
    sp__v3 r = mix_blend(blend, t, a, b);
    return clamp_result ? v3_saturate(r) : r;
}

float sp__svm_mix_float(float fac, float a, float b, int clamp_factor)
{
    float t = clamp_factor ? saturatef(fac) : fac;
    return a + t * (b - a);
}

sp__v3 sp__svm_mix_vector(float fac, sp__v3 a, sp__v3 b, int clamp_factor)
{
    float t = clamp_factor ? saturatef(fac) : fac;
    return sp__v3_add(a, sp__v3_scale(sp__v3_sub(b, a), t));
}

sp__v3 sp__svm_mix_vector_non_uniform(sp__v3 fac, sp__v3 a, sp__v3 b, int clamp_factor)
{
    sp__v3 t = clamp_factor ? v3_saturate(fac) : fac;
    return sp__v3_add(a, sp__v3_mul(t, sp__v3_sub(b, a)));
}

/* ---- ColorRamp: Blender's colour band ------------------------------------ */

/* Blender's own HSV conversion (BLI math_color), used by the colour band. */
static void bl_rgb_to_hsv(const float rgb[3], float hsv[3])
{
    float r = rgb[0], g = rgb[1], b = rgb[2];
    float k = 0.0f;
    if (g < b) {
        float tmp = g;
        g = b;
        b = tmp;
        k = -1.0f;
    }
    float min_gb = b;
    if (r < g) {
        float tmp = r;
        r = g;
        g = tmp;
        k = -2.0f / 6.0f - k;
        min_gb = fmin_c(g, b);
    }
    float chroma = r - min_gb;
    hsv[0] = fabsf(k + (g - b) / (6.0f * chroma + 1e-20f));
    hsv[1] = chroma / (r + 1e-20f);
    hsv[2] = r;
}

static void bl_hue_weights(float h, float *nr, float *ng, float *nb)
{
    *nr = clampf(fabsf(h * 6.0f - 3.0f) - 1.0f, 0.0f, 1.0f);
    *ng = clampf(2.0f - fabsf(h * 6.0f - 2.0f), 0.0f, 1.0f);
    *nb = clampf(2.0f - fabsf(h * 6.0f - 4.0f), 0.0f, 1.0f);
}

static void bl_hsv_to_rgb(const float hsv[3], float rgb[3])
{
    float nr, ng, nb, s = hsv[1], v = hsv[2];
    bl_hue_weights(hsv[0], &nr, &ng, &nb);
    rgb[0] = ((nr - 1.0f) * s + 1.0f) * v;
    rgb[1] = ((ng - 1.0f) * s + 1.0f) * v;
    rgb[2] = ((nb - 1.0f) * s + 1.0f) * v;
}

static void bl_rgb_to_hsl(const float rgb[3], float hsl[3])
{
    sp__v3 r = sp__svm_rgb_to_hsl(v3(rgb[0], rgb[1], rgb[2]));
    hsl[0] = r.x;
    hsl[1] = r.y;
    hsl[2] = r.z;
}

static void bl_hsl_to_rgb(const float hsl[3], float rgb[3])
{
    sp__v3 r = sp__svm_hsl_to_rgb(v3(hsl[0], hsl[1], hsl[2]));
    rgb[0] = r.x;
    rgb[1] = r.y;
    rgb[2] = r.z;
}

/* Hue between h1 (weight mfac) and h2 (weight fac) the way the band's hue
 * interpolation says: the short or long way round, clockwise or not. */
static float hue_interp(sp__svm_ramp_hue_interpolation mode_hue, float mfac, float fac, float h1,
                        float h2)
{
    int mode = 0;
    if (h1 >= 1.0f)
        h1 -= 1.0f;
    if (h2 >= 1.0f)
        h2 -= 1.0f;
    switch (mode_hue) {
    case SP__SVM_RAMP_HUE_NEAR:
        if (h1 < h2 && h2 - h1 > 0.5f)
            mode = 1;
        else if (h1 > h2 && h2 - h1 < -0.5f)
            mode = 2;
        break;
    case SP__SVM_RAMP_HUE_FAR:
        if (h1 == h2)
            mode = 1;
        else if (h1 < h2 && h2 - h1 < 0.5f)
            mode = 1;
        else if (h1 > h2 && h2 - h1 > -0.5f)
            mode = 2;
        break;
    case SP__SVM_RAMP_HUE_CCW:
        if (h1 > h2)
            mode = 2;
        break;
    case SP__SVM_RAMP_HUE_CW:
        if (h1 < h2)
            mode = 1;
        break;
    }
    float h;
    if (mode == 1)
        h = mfac * (h1 + 1.0f) + fac * h2;
    else if (mode == 2)
        h = mfac * h1 + fac * (h2 + 1.0f);
    else
        return mfac * h1 + fac * h2;
    return (h < 1.0f) ? h : h - 1.0f;
}

/* Four-point key weights (Blender's cardinal with tension 0.71, B-spline). */
static void key_weights(float t, float w[4], int cardinal)
{
    float t2 = t * t, t3 = t2 * t;
    if (cardinal) {
        const float fc = 0.71f;
        w[0] = -fc * t3 + 2.0f * fc * t2 - fc * t;
        w[1] = (2.0f - fc) * t3 + (fc - 3.0f) * t2 + 1.0f;
        w[2] = (fc - 2.0f) * t3 + (3.0f - 2.0f * fc) * t2 + fc * t;
        w[3] = fc * t3 - fc * t2;
    }
    else {
        w[0] = -0.16666666f * t3 + 0.5f * t2 - 0.5f * t + 0.16666666f;
        w[1] = 0.5f * t3 - t2 + 0.66666666f;
        w[2] = -0.5f * t3 + 0.5f * t2 + 0.5f * t + 0.16666666f;
        w[3] = 0.16666666f * t3;
    }
}

static void copy4(float out[4], const float in[4]) { memcpy(out, in, 4 * sizeof(float)); }

/* The evaluation proper, on stops sorted by position. */
static void band_evaluate_sorted(const sp__svm_colorband *band, const sp__svm_ramp_stop *d,
                                 float in, float out[4])
{
    int tot = band->stop_count;
    /* Interpolation other than linear only applies in RGB mode. */
    sp__svm_ramp_interpolation ipo =
        (band->color_mode == SP__SVM_RAMP_COLOR_RGB) ? band->interpolation : SP__SVM_RAMP_LINEAR;
    int simple = ipo == SP__SVM_RAMP_LINEAR || ipo == SP__SVM_RAMP_EASE ||
                 ipo == SP__SVM_RAMP_CONSTANT;

    if (tot == 1 || (in <= d[0].position && simple)) {
        copy4(out, d[0].color);
        return;
    }
    /* the first stop whose position is beyond `in` */
    int a = 0;
    while (a < tot && d[a].position <= in)
        a++;
    sp__svm_ramp_stop left, right;
    const sp__svm_ramp_stop *s1, *s2; /* s1 right of in, s2 left of it */
    if (a == tot) {
        s2 = &d[tot - 1];
        right = *s2;
        right.position = 1.0f;
        s1 = &right;
    }
    else if (a == 0) {
        left = d[0];
        left.position = 0.0f;
        s1 = &d[0];
        s2 = &left;
    }
    else {
        s1 = &d[a];
        s2 = &d[a - 1];
    }

    if ((a == tot && simple) || ipo == SP__SVM_RAMP_CONSTANT) {
        copy4(out, s2->color);
        return;
    }
    float fac;
    if (s2->position != s1->position)
        fac = (in - s1->position) / (s2->position - s1->position);
    else
        fac = (a != tot) ? 0.0f : 1.0f;

    if (ipo == SP__SVM_RAMP_B_SPLINE || ipo == SP__SVM_RAMP_CARDINAL) {
        /* s0 beyond s1 on the right, s3 beyond s2 on the left */
        const sp__svm_ramp_stop *s0 = (a >= tot - 1) ? s1 : s1 + 1;
        const sp__svm_ramp_stop *s3 = (a < 2) ? s2 : s2 - 1;
        float w[4];
        fac = clampf(fac, 0.0f, 1.0f);
        key_weights(fac, w, ipo == SP__SVM_RAMP_CARDINAL);
        for (int k = 0; k < 4; k++) {
            float v = w[3] * s3->color[k] + w[2] * s2->color[k] + w[1] * s1->color[k] +
                      w[0] * s0->color[k];
            out[k] = clampf(v, 0.0f, 1.0f);
        }
        return;
    }
    if (ipo == SP__SVM_RAMP_EASE) {
        float fac2 = fac * fac;
        fac = 3.0f * fac2 - 2.0f * fac2 * fac;
    }
    float mfac = 1.0f - fac;
    if (band->color_mode == SP__SVM_RAMP_COLOR_HSV || band->color_mode == SP__SVM_RAMP_COLOR_HSL) {
        float c1[3], c2[3], o[3];
        if (band->color_mode == SP__SVM_RAMP_COLOR_HSV) {
            bl_rgb_to_hsv(s1->color, c1);
            bl_rgb_to_hsv(s2->color, c2);
        }
        else {
            bl_rgb_to_hsl(s1->color, c1);
            bl_rgb_to_hsl(s2->color, c2);
        }
        o[0] = hue_interp(band->hue_interpolation, mfac, fac, c1[0], c2[0]);
        o[1] = mfac * c1[1] + fac * c2[1];
        o[2] = mfac * c1[2] + fac * c2[2];
        out[3] = mfac * s1->color[3] + fac * s2->color[3];
        if (band->color_mode == SP__SVM_RAMP_COLOR_HSV)
            bl_hsv_to_rgb(o, out);
        else
            bl_hsl_to_rgb(o, out);
        return;
    }
    for (int k = 0; k < 4; k++)
        out[k] = mfac * s1->color[k] + fac * s2->color[k];
}

/* Stops sorted by position, ties in file order. */
static void sort_stops(const sp__svm_colorband *band, sp__svm_ramp_stop *d)
{
    int n = band->stop_count;
    for (int i = 0; i < n; i++) {
        sp__svm_ramp_stop s = band->stops[i];
        int j = i;
        while (j > 0 && d[j - 1].position > s.position) {
            d[j] = d[j - 1];
            j--;
        }
        d[j] = s;
    }
}

void sp__svm_colorband_evaluate(const sp__svm_colorband *band, float pos, float out[4])
{
    if (!band || band->stop_count < 1 || band->stop_count > SP__SVM_RAMP_MAX_STOPS) {
        out[0] = out[1] = out[2] = out[3] = 0.0f;
        return;
    }
    sp__svm_ramp_stop d[SP__SVM_RAMP_MAX_STOPS];
    sort_stops(band, d);
    band_evaluate_sorted(band, d, pos, out);
}

void sp__svm_ramp_table_build(const sp__svm_colorband *band, sp__svm_ramp_table *out)
{
    const int n = SP__SVM_RAMP_TABLE_SIZE;
    if (!band || band->stop_count < 1 || band->stop_count > SP__SVM_RAMP_MAX_STOPS) {
        memset(out, 0, sizeof(*out));
        out->interpolate = 1;
        return;
    }
    sp__svm_ramp_stop d[SP__SVM_RAMP_MAX_STOPS];
    sort_stops(band, d);
    for (int i = 0; i < n; i++)
        band_evaluate_sorted(band, d, (float)i / (float)(n - 1), out->rgba[i]);
    out->interpolate = band->interpolation != SP__SVM_RAMP_CONSTANT;
}

void sp__svm_color_ramp(const sp__svm_ramp_table *table, float fac, sp__v3 *out_color,
                        float *out_alpha)
{
    const int n = SP__SVM_RAMP_TABLE_SIZE;
    float f = saturatef(fac) * (float)(n - 1);
    int i = (int)f; /* f is in [0, n - 1] (NaN: saturatef keeps it, the clamp below fixes i) */
    if (!(i >= 0))
        i = 0;
    if (i > n - 1)
        i = n - 1;
    float t = f - (float)i;
    float c[4];
    copy4(c, table->rgba[i]);
    if (table->interpolate && t > 0.0f) {
        for (int k = 0; k < 4; k++)
            c[k] = (1.0f - t) * c[k] + t * table->rgba[i + 1][k];
    }
    if (out_color)
        *out_color = v3(c[0], c[1], c[2]);
    if (out_alpha)
        *out_alpha = c[3];
}

/* ---- curves: Cycles' table lookup ---------------------------------------- */

static float curve_lookup(const sp__svm_curve_table *tab, int ch, float f)
{
    const int n = SP__SVM_RAMP_TABLE_SIZE;
    if ((f < 0.0f || f > 1.0f) && tab->extrapolate) {
        float t0, dy;
        if (f < 0.0f) {
            t0 = tab->values[0][ch];
            dy = t0 - tab->values[1][ch];
            f = -f;
        }
        else {
            t0 = tab->values[n - 1][ch];
            dy = t0 - tab->values[n - 2][ch];
            f = f - 1.0f;
        }
        return t0 + dy * f * (float)(n - 1);
    }
    f = saturatef(f) * (float)(n - 1);
    int i = (int)f;
    if (!(i >= 0))
        i = 0;
    if (i > n - 1)
        i = n - 1;
    float t = f - (float)i;
    float a = tab->values[i][ch];
    if (t > 0.0f)
        a = (1.0f - t) * a + t * tab->values[i + 1][ch];
    return a;
}

sp__v3 sp__svm_rgb_curves(const sp__svm_curve_table *table, float fac, sp__v3 in)
{
    float range = table->max_x - table->min_x;
    float r = curve_lookup(table, 0, (in.x - table->min_x) / range);
    float g = curve_lookup(table, 1, (in.y - table->min_x) / range);
    float b = curve_lookup(table, 2, (in.z - table->min_x) / range);
    return sp__v3_add(sp__v3_scale(in, 1.0f - fac), sp__v3_scale(v3(r, g, b), fac));
}

sp__v3 sp__svm_vector_curves(const sp__svm_curve_table *table, float fac, sp__v3 in)
{
    return sp__svm_rgb_curves(table, fac, in);
}

float sp__svm_float_curve(const sp__svm_curve_table *table, float fac, float value)
{
    float range = table->max_x - table->min_x;
    float v = curve_lookup(table, 0, (value - table->min_x) / range);
    return (1.0f - fac) * value + fac * v;
}

/* ---- curves: Blender's curve mapping from the control points ------------- */

static const sp__svm_ident curve_handles[] = {
    {"AUTO", SP__SVM_CURVE_HANDLE_AUTO},
    {"AUTO_CLAMPED", SP__SVM_CURVE_HANDLE_AUTO_CLAMPED},
    {"VECTOR", SP__SVM_CURVE_HANDLE_VECTOR},
};

int sp__svm_curve_handle_parse(const char *id, int *out) { return SP__SVM_IDENT_LOOKUP(curve_handles, id, out); }

#define CM_RESOL 32
#define CM_TABLE 256

enum { H_AUTO = 1, H_VECT = 2, H_AUTO_ANIM = 4 };

typedef struct bezt {
    float vec[3][3]; /* left handle, key, right handle */
    int h1, h2;
} bezt;

/* One curve's table as Blender keeps it (CurveMap after curvemap_make_table). */
typedef struct cm_table {
    float mintable, range; /* range: 1 / x step */
    float ext_in[2], ext_out[2];
    float x[CM_TABLE + 1], y[CM_TABLE + 1];
    int extrapolate;
} cm_table;

static float len2f(float x, float y) { return sqrtf(x * x + y * y); }

/* The handles of one key from its neighbours (Blender's calchandle_curvemap:
 * auto handles along the bisector, 2.5614 the length divisor; vector handles
 * a third of the way to the neighbour; auto-clamped ones flat at extrema). */
static void calc_handle(bezt *b, const bezt *prev, const bezt *next)
{
    const float *p1, *p3;
    float *p2 = b->vec[1];
    float pt[2];
    if (!prev) {
        p3 = next->vec[1];
        pt[0] = 2.0f * p2[0] - p3[0];
        pt[1] = 2.0f * p2[1] - p3[1];
        p1 = pt;
    }
    else {
        p1 = prev->vec[1];
    }
    if (!next) {
        p1 = prev->vec[1];
        pt[0] = 2.0f * p2[0] - p1[0];
        pt[1] = 2.0f * p2[1] - p1[1];
        p3 = pt;
    }
    else {
        p3 = next->vec[1];
    }
    float da[2] = {p2[0] - p1[0], p2[1] - p1[1]};
    float db[2] = {p3[0] - p2[0], p3[1] - p2[1]};
    float len_a = len2f(da[0], da[1]);
    float len_b = len2f(db[0], db[1]);
    if (len_a == 0.0f)
        len_a = 1.0f;
    if (len_b == 0.0f)
        len_b = 1.0f;
    int auto1 = b->h1 == H_AUTO || b->h1 == H_AUTO_ANIM;
    int auto2 = b->h2 == H_AUTO || b->h2 == H_AUTO_ANIM;
    if (auto1 || auto2) {
        float t[2] = {db[0] / len_b + da[0] / len_a, db[1] / len_b + da[1] / len_a};
        float len = len2f(t[0], t[1]) * 2.5614f;
        if (len != 0.0f) {
            if (auto1) {
                len_a /= len;
                b->vec[0][0] = p2[0] + t[0] * -len_a;
                b->vec[0][1] = p2[1] + t[1] * -len_a;
                if (b->h1 == H_AUTO_ANIM && next && prev) {
                    float yd1 = prev->vec[1][1] - b->vec[1][1];
                    float yd2 = next->vec[1][1] - b->vec[1][1];
                    if ((yd1 <= 0.0f && yd2 <= 0.0f) || (yd1 >= 0.0f && yd2 >= 0.0f))
                        b->vec[0][1] = b->vec[1][1];
                    else if (yd1 <= 0.0f) {
                        if (prev->vec[1][1] > b->vec[0][1])
                            b->vec[0][1] = prev->vec[1][1];
                    }
                    else if (prev->vec[1][1] < b->vec[0][1])
                        b->vec[0][1] = prev->vec[1][1];
                }
            }
            if (auto2) {
                len_b /= len;
                b->vec[2][0] = p2[0] + t[0] * len_b;
                b->vec[2][1] = p2[1] + t[1] * len_b;
                if (b->h2 == H_AUTO_ANIM && next && prev) {
                    float yd1 = prev->vec[1][1] - b->vec[1][1];
                    float yd2 = next->vec[1][1] - b->vec[1][1];
                    if ((yd1 <= 0.0f && yd2 <= 0.0f) || (yd1 >= 0.0f && yd2 >= 0.0f))
                        b->vec[2][1] = b->vec[1][1];
                    else if (yd1 <= 0.0f) {
                        if (next->vec[1][1] < b->vec[2][1])
                            b->vec[2][1] = next->vec[1][1];
                    }
                    else if (next->vec[1][1] > b->vec[2][1])
                        b->vec[2][1] = next->vec[1][1];
                }
            }
        }
    }
    if (b->h1 == H_VECT) {
        b->vec[0][0] = p2[0] + da[0] * (-1.0f / 3.0f);
        b->vec[0][1] = p2[1] + da[1] * (-1.0f / 3.0f);
    }
    if (b->h2 == H_VECT) {
        b->vec[2][0] = p2[0] + db[0] * (1.0f / 3.0f);
        b->vec[2][1] = p2[1] + db[1] * (1.0f / 3.0f);
    }
}

/* Handles shortened so that a segment's x stays monotonic. */
static void correct_bezpart(const float v1[3], float v2[3], float v3[3], const float v4[3])
{
    float h1[2] = {v1[0] - v2[0], v1[1] - v2[1]};
    float h2[2] = {v4[0] - v3[0], v4[1] - v3[1]};
    float len = v4[0] - v1[0];
    float len1 = fabsf(h1[0]), len2 = fabsf(h2[0]);
    if (len1 + len2 == 0.0f)
        return;
    if (len1 + len2 > len) {
        float fac = len / (len1 + len2);
        v2[0] = v1[0] - fac * h1[0];
        v2[1] = v1[1] - fac * h1[1];
        v3[0] = v4[0] - fac * h2[0];
        v3[1] = v4[1] - fac * h2[1];
    }
}

/* it + 1 points of a cubic Bezier in one coordinate, by forward differences. */
static void forward_diff(float q0, float q1, float q2, float q3, float *p, int it, int stride)
{
    float f = (float)it;
    float rt0 = q0;
    float rt1 = 3.0f * (q1 - q0) / f;
    f *= f;
    float rt2 = 3.0f * (q0 - 2.0f * q1 + q2) / f;
    f *= (float)it;
    float rt3 = (q3 - q0 + 3.0f * (q1 - q2)) / f;
    q0 = rt0;
    q1 = rt1 + rt2 + rt3;
    q2 = 2.0f * rt2 + 6.0f * rt3;
    q3 = 6.0f * rt3;
    for (int a = 0; a <= it; a++) {
        *p = q0;
        p += stride;
        q0 += q1;
        q1 += q2;
        q2 += q3;
    }
}

static float calc_extend(const cm_table *c, float x, const float first[2], const float last[2])
{
    if (x <= first[0]) {
        if (!c->extrapolate)
            return first[1];
        if (c->ext_in[0] == 0.0f)
            return first[1] + c->ext_in[1] * 10000.0f;
        return first[1] + c->ext_in[1] * (x - first[0]) / c->ext_in[0];
    }
    if (x >= last[0]) {
        if (!c->extrapolate)
            return last[1];
        if (c->ext_out[0] == 0.0f)
            return last[1] - c->ext_out[1] * 10000.0f;
        return last[1] + c->ext_out[1] * (x - last[0]) / c->ext_out[0];
    }
    return 0.0f;
}

static int make_cm_table(const sp__svm_curve_map *m, float clip_xmin, float clip_xmax,
                         int extrapolate, cm_table *c)
{
    int n = m->point_count;
    if (n < 2 || n > SP__SVM_CURVE_MAX_POINTS || !m->points)
        return -1;
    for (int a = 1; a < n; a++)
        if (!(m->points[a].x >= m->points[a - 1].x))
            return -1;
    bezt *bz = calloc((size_t)n, sizeof *bz);
    float *all = malloc(sizeof(float) * 2 * (size_t)(n - 1) * CM_RESOL);
    if (!bz || !all) {
        free(bz);
        free(all);
        return -1;
    }
    float mintable = clip_xmin, maxtable = clip_xmax;
    for (int a = 0; a < n; a++) {
        mintable = fmin_c(mintable, m->points[a].x);
        maxtable = fmax_c(maxtable, m->points[a].x);
        bz[a].vec[1][0] = m->points[a].x;
        bz[a].vec[1][1] = m->points[a].y;
        int h = m->points[a].handle == SP__SVM_CURVE_HANDLE_VECTOR         ? H_VECT
                : m->points[a].handle == SP__SVM_CURVE_HANDLE_AUTO_CLAMPED ? H_AUTO_ANIM
                                                                           : H_AUTO;
        bz[a].h1 = bz[a].h2 = h;
    }
    for (int a = 0; a < n; a++)
        calc_handle(&bz[a], a > 0 ? &bz[a - 1] : NULL, a < n - 1 ? &bz[a + 1] : NULL);
    /* the end handles point to the closest handle instead of the next key */
    if (n > 2) {
        if (bz[0].h2 == H_AUTO) {
            float hlen = len2f(bz[0].vec[2][0] - bz[0].vec[1][0], bz[0].vec[2][1] - bz[0].vec[1][1]);
            float v[2] = {bz[1].vec[0][0], bz[1].vec[0][1]};
            if (v[0] < bz[0].vec[1][0])
                v[0] = bz[0].vec[1][0];
            v[0] -= bz[0].vec[1][0];
            v[1] -= bz[0].vec[1][1];
            float nlen = len2f(v[0], v[1]);
            if (nlen > FLT_EPSILON) {
                v[0] *= hlen / nlen;
                v[1] *= hlen / nlen;
                bz[0].vec[2][0] = v[0] + bz[0].vec[1][0];
                bz[0].vec[2][1] = v[1] + bz[0].vec[1][1];
                bz[0].vec[0][0] = bz[0].vec[1][0] - v[0];
                bz[0].vec[0][1] = bz[0].vec[1][1] - v[1];
            }
        }
        int a = n - 1;
        if (bz[a].h2 == H_AUTO) {
            float hlen = len2f(bz[a].vec[1][0] - bz[a].vec[0][0], bz[a].vec[1][1] - bz[a].vec[0][1]);
            float v[2] = {bz[a - 1].vec[2][0], bz[a - 1].vec[2][1]};
            if (v[0] > bz[a].vec[1][0])
                v[0] = bz[a].vec[1][0];
            v[0] -= bz[a].vec[1][0];
            v[1] -= bz[a].vec[1][1];
            float nlen = len2f(v[0], v[1]);
            if (nlen > FLT_EPSILON) {
                v[0] *= hlen / nlen;
                v[1] *= hlen / nlen;
                bz[a].vec[0][0] = v[0] + bz[a].vec[1][0];
                bz[a].vec[0][1] = v[1] + bz[a].vec[1][1];
                bz[a].vec[2][0] = bz[a].vec[1][0] - v[0];
                bz[a].vec[2][1] = bz[a].vec[1][1] - v[1];
            }
        }
    }
    int total = (n - 1) * CM_RESOL;
    for (int a = 0; a < n - 1; a++) {
        float *p = all + 2 * a * CM_RESOL;
        correct_bezpart(bz[a].vec[1], bz[a].vec[2], bz[a + 1].vec[0], bz[a + 1].vec[1]);
        forward_diff(bz[a].vec[1][0], bz[a].vec[2][0], bz[a + 1].vec[0][0], bz[a + 1].vec[1][0], p,
                     CM_RESOL - 1, 2);
        forward_diff(bz[a].vec[1][1], bz[a].vec[2][1], bz[a + 1].vec[0][1], bz[a + 1].vec[1][1],
                     p + 1, CM_RESOL - 1, 2);
    }
    /* the end handles' directions, for extrapolation */
    c->ext_in[0] = bz[0].vec[0][0] - bz[0].vec[1][0];
    c->ext_in[1] = bz[0].vec[0][1] - bz[0].vec[1][1];
    float r = sqrtf(c->ext_in[0] * c->ext_in[0] + c->ext_in[1] * c->ext_in[1]);
    c->ext_in[0] /= r;
    c->ext_in[1] /= r;
    c->ext_out[0] = bz[n - 1].vec[1][0] - bz[n - 1].vec[2][0];
    c->ext_out[1] = bz[n - 1].vec[1][1] - bz[n - 1].vec[2][1];
    r = sqrtf(c->ext_out[0] * c->ext_out[0] + c->ext_out[1] * c->ext_out[1]);
    c->ext_out[0] /= r;
    c->ext_out[1] /= r;
    c->extrapolate = extrapolate;
    free(bz);

    float range = (1.0f / 256.0f) * (maxtable - mintable);
    c->mintable = mintable;
    c->range = 1.0f / range;
    const float *first = all, *last = all + 2 * (total - 1), *p = all;
    for (int a = 0; a <= CM_TABLE; a++) {
        float cur_x = mintable + range * (float)a;
        c->x[a] = cur_x;
        while (cur_x >= p[0] && p != last)
            p += 2;
        if (p == first || (p == last && cur_x >= p[0])) {
            c->y[a] = calc_extend(c, cur_x, first, last);
        }
        else {
            float f1 = p[0] - p[-2];
            float f2 = p[0] - cur_x;
            f1 = (f1 > FLT_EPSILON) ? f2 / f1 : 0.0f;
            c->y[a] = f1 * p[-1] + (1.0f - f1) * p[1];
        }
    }
    free(all);
    return 0;
}

/* BKE_curvemap_evaluateF: what Cycles' sync calls (through the RNA
 * CurveMapping.evaluate), which does not clip to the view rectangle. */
static float cm_evaluate(const cm_table *c, float value)
{
    float fi = (value - c->mintable) * c->range;
    float v;
    if (isnan(fi)) {
        v = c->y[0];
    }
    else if (fi < 0.0f || fi > (float)CM_TABLE) {
        float first[2] = {c->x[0], c->y[0]}, last[2] = {c->x[CM_TABLE], c->y[CM_TABLE]};
        v = calc_extend(c, value, first, last);
    }
    else {
        int i = (int)fi;
        if (i >= CM_TABLE) {
            v = c->y[CM_TABLE];
        }
        else {
            fi -= (float)i;
            v = (1.0f - fi) * c->y[i] + fi * c->y[i + 1];
        }
    }
    return v;
}

int sp__svm_curve_table_from_mapping(const sp__svm_curve_mapping *m, sp__svm_curve_table *out)
{
    int nc = m->kind == SP__SVM_CURVE_RGB ? 4 : m->kind == SP__SVM_CURVE_VECTOR ? 3 : 1;
    cm_table *t = malloc(sizeof(cm_table) * (size_t)nc);
    if (!t)
        return -1;
    for (int k = 0; k < nc; k++) {
        if (make_cm_table(&m->curves[k], m->clip_min_x, m->clip_max_x, m->extrapolate, &t[k]) !=
            0) {
            free(t);
            return -1;
        }
    }
    /* Cycles' sync: the range of the first and last points over the curves */
    float min_x = FLT_MAX, max_x = -FLT_MAX;
    for (int k = 0; k < nc; k++) {
        const sp__svm_curve_map *c = &m->curves[k];
        if (c->points[0].x < min_x)
            min_x = c->points[0].x;
        if (c->points[c->point_count - 1].x > max_x)
            max_x = c->points[c->point_count - 1].x;
    }
    float range_x = max_x - min_x;
    memset(out, 0, sizeof *out);
    out->min_x = min_x;
    out->max_x = max_x;
    out->extrapolate = m->extrapolate;
    for (int i = 0; i < SP__SVM_RAMP_TABLE_SIZE; i++) {
        float x = min_x + (float)i / (float)(SP__SVM_RAMP_TABLE_SIZE - 1) * range_x;
        if (m->kind == SP__SVM_CURVE_RGB) {
            float c = cm_evaluate(&t[3], x);
            for (int k = 0; k < 3; k++)
                out->values[i][k] = cm_evaluate(&t[k], c);
        }
        else {
            for (int k = 0; k < nc; k++)
                out->values[i][k] = cm_evaluate(&t[k], x);
        }
    }
    free(t);
    return 0;
}

/* ---- Separate / Combine -------------------------------------------------- */

sp__v3 sp__svm_separate_color(sp__svm_color_space_mode mode, sp__v3 color)
{
    switch (mode) {
    case SP__SVM_COLOR_MODE_HSV: return sp__svm_rgb_to_hsv(color);
    case SP__SVM_COLOR_MODE_HSL: return sp__svm_rgb_to_hsl(color);
    case SP__SVM_COLOR_MODE_RGB: break;
    }
    return color;
}

sp__v3 sp__svm_combine_color(sp__svm_color_space_mode mode, sp__v3 c)
{
    switch (mode) {
    case SP__SVM_COLOR_MODE_HSV: return sp__svm_hsv_to_rgb(c);
    case SP__SVM_COLOR_MODE_HSL: return sp__svm_hsl_to_rgb(c);
    case SP__SVM_COLOR_MODE_RGB: break;
    }
    return c;
}

/* ---- colour adjustments --------------------------------------------------- */

sp__v3 sp__svm_hue_saturation_value(float hue, float saturation, float value, float fac,
                                    sp__v3 color)
{
    sp__v3 hsv = sp__svm_rgb_to_hsv(color);
    float h = hsv.x + hue + 0.5f;
    hsv.x = h - floorf(h);
    hsv.y = saturatef(hsv.y * saturation);
    hsv.z *= value;
    sp__v3 c = sp__svm_hsv_to_rgb(hsv);
    c = v3(fac * c.x + (1.0f - fac) * color.x, fac * c.y + (1.0f - fac) * color.y,
           fac * c.z + (1.0f - fac) * color.z);
    return v3_max0(c);
}

sp__v3 sp__svm_bright_contrast(sp__v3 color, float bright, float contrast)
{
    float a = 1.0f + contrast;
    float b = bright - contrast * 0.5f;
    return v3_max0(v3(a * color.x + b, a * color.y + b, a * color.z + b));
}

sp__v3 sp__svm_gamma(sp__v3 color, float gamma)
{
    if (gamma == 0.0f)
        return v3(1.0f, 1.0f, 1.0f);
    if (color.x > 0.0f)
        color.x = powf(color.x, gamma);
    if (color.y > 0.0f)
        color.y = powf(color.y, gamma);
    if (color.z > 0.0f)
        color.z = powf(color.z, gamma);
    return color;
}

static float invert1(float c, float fac) { return fac * (1.0f - c) + (1.0f - fac) * c; }

sp__v3 sp__svm_invert(float fac, sp__v3 color)
{
    return v3(invert1(color.x, fac), invert1(color.y, fac), invert1(color.z, fac));
}

float sp__svm_rgb_to_bw(sp__v3 c)
{
    /* Cycles' rgb_to_y of Blender 3.4's default configuration (scene linear
     * Rec.709): the Y row of its srgb_to_xyz matrix. */
    return 0.2126729f * c.x + 0.7151522f * c.y + 0.0721750f * c.z;
}

/* ---- Blackbody ------------------------------------------------------------ */

/* Cycles 3.4's fit of the Planckian locus in Rec.709 (kernel/tables.h):
 * R and G as a / t + b t + c, B as ((a t + b) t + c) t + d, per range of t. */
static const float bb_r[7][3] = {
    {1.61919106e+03f, -2.05010916e-03f, 5.02995757e+00f},
    {2.48845471e+03f, -1.11330907e-03f, 3.22621544e+00f},
    {3.34143193e+03f, -4.86551192e-04f, 1.76486769e+00f},
    {4.09461742e+03f, -1.27446582e-04f, 7.25731635e-01f},
    {4.67028036e+03f, 2.91258199e-05f, 1.26703442e-01f},
    {4.59509185e+03f, 2.87495649e-05f, 1.50345020e-01f},
    {3.78717450e+03f, 9.35907826e-06f, 3.99075871e-01f},
};
static const float bb_g[7][3] = {
    {-4.88999748e+02f, 6.04330754e-04f, -7.55807526e-02f},
    {-7.55994277e+02f, 3.16730098e-04f, 4.78306139e-01f},
    {-1.02363977e+03f, 1.20223470e-04f, 9.36662319e-01f},
    {-1.26571316e+03f, 4.87340896e-06f, 1.27054498e+00f},
    {-1.42529332e+03f, -4.01150431e-05f, 1.43972784e+00f},
    {-1.17554822e+03f, -2.16378048e-05f, 1.30408023e+00f},
    {-5.00799571e+02f, -4.59832026e-06f, 1.09098763e+00f},
};
static const float bb_b[7][4] = {
    {5.96945309e-11f, -4.85742887e-08f, -9.70622247e-05f, -4.07936148e-03f},
    {2.40430366e-11f, 5.55021075e-08f, -1.98503712e-04f, 2.89312858e-02f},
    {-1.40949732e-11f, 1.89878968e-07f, -3.56632824e-04f, 9.10767778e-02f},
    {-3.61460868e-11f, 2.84822009e-07f, -4.93211319e-04f, 1.56723440e-01f},
    {-1.97075738e-11f, 1.75359352e-07f, -2.50542825e-04f, -2.22783266e-02f},
    {-1.61997957e-13f, -1.64216008e-08f, 3.86216271e-04f, -7.38077418e-01f},
    {6.72650283e-13f, -2.73078809e-08f, 4.24098264e-04f, -7.52335691e-01f},
};

sp__v3 sp__svm_blackbody(float t)
{
    sp__v3 c;
    if (t >= 12000.0f) {
        c = v3(0.8262954810464208f, 0.9945080501520986f, 1.566307710274283f);
    }
    else if (t < 800.0f) {
        c = v3(5.413294490189271f, -0.20319390035873933f, -0.0822535242887164f);
    }
    else {
        int i = (t >= 6365.0f) ? 6
                : (t >= 3315.0f) ? 5
                : (t >= 1902.0f) ? 4
                : (t >= 1449.0f) ? 3
                : (t >= 1167.0f) ? 2
                : (t >= 965.0f) ? 1
                                 : 0;
        const float *r = bb_r[i], *g = bb_g[i], *b = bb_b[i];
        float t_inv = 1.0f / t;
        c = v3(r[0] * t_inv + r[1] * t + r[2], g[0] * t_inv + g[1] * t + g[2],
               ((b[0] * t + b[1]) * t + b[2]) * t + b[3]);
    }
    /* Rec.709 to scene linear is the identity for the default configuration. */
    return v3_max0(c);
}

/* ---- Wavelength ------------------------------------------------------------ */

/* CIE 1931 2-degree colour matching functions x, y, z, 380..780 nm in 5 nm
 * steps (the table Cycles 3.4 uses, four decimals). */
static const float cie_xyz[81][3] = {
    {0.0014f, 0.0000f, 0.0065f}, {0.0022f, 0.0001f, 0.0105f}, {0.0042f, 0.0001f, 0.0201f},
    {0.0076f, 0.0002f, 0.0362f}, {0.0143f, 0.0004f, 0.0679f}, {0.0232f, 0.0006f, 0.1102f},
    {0.0435f, 0.0012f, 0.2074f}, {0.0776f, 0.0022f, 0.3713f}, {0.1344f, 0.0040f, 0.6456f},
    {0.2148f, 0.0073f, 1.0391f}, {0.2839f, 0.0116f, 1.3856f}, {0.3285f, 0.0168f, 1.6230f},
    {0.3483f, 0.0230f, 1.7471f}, {0.3481f, 0.0298f, 1.7826f}, {0.3362f, 0.0380f, 1.7721f},
    {0.3187f, 0.0480f, 1.7441f}, {0.2908f, 0.0600f, 1.6692f}, {0.2511f, 0.0739f, 1.5281f},
    {0.1954f, 0.0910f, 1.2876f}, {0.1421f, 0.1126f, 1.0419f}, {0.0956f, 0.1390f, 0.8130f},
    {0.0580f, 0.1693f, 0.6162f}, {0.0320f, 0.2080f, 0.4652f}, {0.0147f, 0.2586f, 0.3533f},
    {0.0049f, 0.3230f, 0.2720f}, {0.0024f, 0.4073f, 0.2123f}, {0.0093f, 0.5030f, 0.1582f},
    {0.0291f, 0.6082f, 0.1117f}, {0.0633f, 0.7100f, 0.0782f}, {0.1096f, 0.7932f, 0.0573f},
    {0.1655f, 0.8620f, 0.0422f}, {0.2257f, 0.9149f, 0.0298f}, {0.2904f, 0.9540f, 0.0203f},
    {0.3597f, 0.9803f, 0.0134f}, {0.4334f, 0.9950f, 0.0087f}, {0.5121f, 1.0000f, 0.0057f},
    {0.5945f, 0.9950f, 0.0039f}, {0.6784f, 0.9786f, 0.0027f}, {0.7621f, 0.9520f, 0.0021f},
    {0.8425f, 0.9154f, 0.0018f}, {0.9163f, 0.8700f, 0.0017f}, {0.9786f, 0.8163f, 0.0014f},
    {1.0263f, 0.7570f, 0.0011f}, {1.0567f, 0.6949f, 0.0010f}, {1.0622f, 0.6310f, 0.0008f},
    {1.0456f, 0.5668f, 0.0006f}, {1.0026f, 0.5030f, 0.0003f}, {0.9384f, 0.4412f, 0.0002f},
    {0.8544f, 0.3810f, 0.0002f}, {0.7514f, 0.3210f, 0.0001f}, {0.6424f, 0.2650f, 0.0000f},
    {0.5419f, 0.2170f, 0.0000f}, {0.4479f, 0.1750f, 0.0000f}, {0.3608f, 0.1382f, 0.0000f},
    {0.2835f, 0.1070f, 0.0000f}, {0.2187f, 0.0816f, 0.0000f}, {0.1649f, 0.0610f, 0.0000f},
    {0.1212f, 0.0446f, 0.0000f}, {0.0874f, 0.0320f, 0.0000f}, {0.0636f, 0.0232f, 0.0000f},
    {0.0468f, 0.0170f, 0.0000f}, {0.0329f, 0.0119f, 0.0000f}, {0.0227f, 0.0082f, 0.0000f},
    {0.0158f, 0.0057f, 0.0000f}, {0.0114f, 0.0041f, 0.0000f}, {0.0081f, 0.0029f, 0.0000f},
    {0.0058f, 0.0021f, 0.0000f}, {0.0041f, 0.0015f, 0.0000f}, {0.0029f, 0.0010f, 0.0000f},
    {0.0020f, 0.0007f, 0.0000f}, {0.0014f, 0.0005f, 0.0000f}, {0.0010f, 0.0004f, 0.0000f},
    {0.0007f, 0.0002f, 0.0000f}, {0.0005f, 0.0002f, 0.0000f}, {0.0003f, 0.0001f, 0.0000f},
    {0.0002f, 0.0001f, 0.0000f}, {0.0002f, 0.0001f, 0.0000f}, {0.0001f, 0.0000f, 0.0000f},
    {0.0001f, 0.0000f, 0.0000f}, {0.0001f, 0.0000f, 0.0000f}, {0.0000f, 0.0000f, 0.0000f},
};

/* XYZ to scene linear of Blender 3.4's default configuration: the inverse of
 * its srgb_to_xyz.spimtx (which Cycles reaches through aces_interchange). */
static const float xyz_to_rgb[3][3] = {
    {3.240454836f, -1.537138850f, -0.498531547f},
    {-0.969266390f, 1.876010929f, 0.041556082f},
    {0.055643420f, -0.204025854f, 1.057225162f},
};

sp__v3 sp__svm_wavelength(float lambda_nm)
{
    float ii = (lambda_nm - 380.0f) * (1.0f / 5.0f); /* 0..80 */
    sp__v3 xyz = v3(0.0f, 0.0f, 0.0f);
    /* Cycles truncates ii toward zero (float_to_int) and keeps 0 <= i < 80:
     * ii in (-1, 0) extrapolates the first interval, 780 nm and beyond give
     * black. */
    if (ii > -1.0f && ii < 80.0f) {
        int i = (int)ii;
        float f = ii - (float)i;
        sp__v3 c0 = v3(cie_xyz[i][0], cie_xyz[i][1], cie_xyz[i][2]);
        sp__v3 c1 = v3(cie_xyz[i + 1][0], cie_xyz[i + 1][1], cie_xyz[i + 1][2]);
        xyz = interp(c0, c1, f);
    }
    sp__v3 rgb = v3(xyz_to_rgb[0][0] * xyz.x + xyz_to_rgb[0][1] * xyz.y + xyz_to_rgb[0][2] * xyz.z,
                    xyz_to_rgb[1][0] * xyz.x + xyz_to_rgb[1][1] * xyz.y + xyz_to_rgb[1][2] * xyz.z,
                    xyz_to_rgb[2][0] * xyz.x + xyz_to_rgb[2][1] * xyz.y + xyz_to_rgb[2][2] * xyz.z);
    rgb = sp__v3_scale(rgb, 1.0f / 2.52f);
    return v3_max0(rgb);
}
