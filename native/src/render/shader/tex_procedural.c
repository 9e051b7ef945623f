/*
 * tex_procedural.c - Blender 3.4 / Cycles procedural texture nodes (see
 * tex_procedural.h for the contract).
 *
 * Written from the published algorithms (Perlin's improved noise, Musgrave's
 * fractal terrains in "Texturing and Modeling", Worley/Voronoi cells with
 * Quilez' smooth minimum and edge distance) following the semantics of
 * Cycles' SVM kernels: the same hashes (hash.h), gradient sets, fade,
 * interpolation order, scaling constants, seeds and clamps, in single
 * precision.  Where Cycles' CPU kernel takes its SIMD path (2D-4D Perlin
 * noise) the interpolation is written in the form that path uses,
 * a + t * (b - a), interpolating along x, then y, z, w.
 *
 * Rounding as Blender's binary does it.  Blender's x86-64 Cycles kernel for
 * AVX2 CPUs is compiled with FMA contraction and fast-math, and these
 * choices were measured against it (tests/tex_nodes.py) rather than guessed:
 *   - fade and the interpolation steps of Perlin noise are fused
 *     multiply-adds (fmaf): without them noise differs by up to 7e-5 after
 *     distortion and octaves amplify the last-bit differences;
 *   - the Wave texture's bias (co * scale + 1e-6) is one fused multiply-add:
 *     its band phase at large coordinates depends on that last bit (the
 *     SAW/TRI profiles then differ by up to 0.5 without it);
 *   - Voronoi's Position/W outputs of 2D and 4D are multiplied by 1 / scale
 *     (the 1D and 3D ones divided), which makes them bit-identical to
 *     Blender's where a 1-ulp difference is 0.008 at |x| ~ 1e5.
 * fmaf is the C99 correctly rounded function, so the results do not depend
 * on whether the machine running synthpipe has an FMA unit.
 */
#include "render/shader/tex_procedural.h"
#include "render/shader/ident.h"

/* The rounding is spelled out (fmaf where Blender fuses, plain operations
 * elsewhere): the compiler must not fuse on its own.  GCC does not in ISO C
 * mode (-std=c11, as the build sets); clang is told here.  Never build this
 * file with -ffast-math. */
#ifdef __clang__
#pragma STDC FP_CONTRACT OFF
#endif

#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "render/shader/hash.h"

#define SP__M_2PI_F 6.28318530717958647692f
#define SP__M_PI_2_F 1.57079632679489661923f

/* ======================================================================
 * Small float helpers with Cycles' semantics
 * ====================================================================== */

/* (int)f as the x86 conversion gives it (cvttss2si): out of range or NaN
 * gives INT_MIN, without the undefined behaviour of the C cast. */
static inline int f2i(float f)
{
    return (f >= -2147483648.0f && f < 2147483648.0f) ? (int)f : INT_MIN;
}
static inline float clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
static inline float saturatef(float x) { return clampf(x, 0.0f, 1.0f); }
static inline float mixf(float a, float b, float t) { return fmaf(t, b - a, a); }
static inline float ensure_finite(float v) { return isfinite(v) ? v : 0.0f; }
static inline float safe_divide(float a, float b) { return b != 0.0f ? a / b : 0.0f; }
static inline float minf(float a, float b) { return a < b ? a : b; }
static inline float maxf(float a, float b) { return a > b ? a : b; }

/* Cycles smoothstep(0, 1, x). */
static inline float smoothstep01(float x)
{
    if (x < 0.0f)
        return 0.0f;
    if (x >= 1.0f)
        return 1.0f;
    return (3.0f - 2.0f * x) * (x * x);
}

/* floor and fraction; the lattice index as uint32 (Cycles' int arithmetic
 * wraps the same way). */
static inline float floorfrac(float x, uint32_t *i)
{
    float f = floorf(x);
    *i = (uint32_t)f2i(f);
    return x - f;
}

/* ======================================================================
 * Enum parsers
 * ====================================================================== */

static const sp__svm_ident dims_ids[] = {
    {"1D", SP__SVM_DIM_1D}, {"2D", SP__SVM_DIM_2D}, {"3D", SP__SVM_DIM_3D}, {"4D", SP__SVM_DIM_4D}};

int sp__svm_noise_dimensions_parse(const char *id, int *out) { return SP__SVM_IDENT_LOOKUP(dims_ids, id, out); }
int sp__svm_white_noise_dimensions_parse(const char *id, int *out) { return SP__SVM_IDENT_LOOKUP(dims_ids, id, out); }
int sp__svm_voronoi_dimensions_parse(const char *id, int *out) { return SP__SVM_IDENT_LOOKUP(dims_ids, id, out); }
int sp__svm_musgrave_dimensions_parse(const char *id, int *out) { return SP__SVM_IDENT_LOOKUP(dims_ids, id, out); }

int sp__svm_voronoi_feature_parse(const char *id, int *out)
{
    static const sp__svm_ident t[] = {{"F1", SP__SVM_VORONOI_F1},
                                     {"F2", SP__SVM_VORONOI_F2},
                                     {"SMOOTH_F1", SP__SVM_VORONOI_SMOOTH_F1},
                                     {"DISTANCE_TO_EDGE", SP__SVM_VORONOI_DISTANCE_TO_EDGE},
                                     {"N_SPHERE_RADIUS", SP__SVM_VORONOI_N_SPHERE_RADIUS}};
    return SP__SVM_IDENT_LOOKUP(t, id, out);
}

int sp__svm_voronoi_distance_parse(const char *id, int *out)
{
    static const sp__svm_ident t[] = {{"EUCLIDEAN", SP__SVM_VORONOI_EUCLIDEAN},
                                     {"MANHATTAN", SP__SVM_VORONOI_MANHATTAN},
                                     {"CHEBYCHEV", SP__SVM_VORONOI_CHEBYCHEV},
                                     {"MINKOWSKI", SP__SVM_VORONOI_MINKOWSKI}};
    return SP__SVM_IDENT_LOOKUP(t, id, out);
}

int sp__svm_musgrave_type_parse(const char *id, int *out)
{
    static const sp__svm_ident t[] = {{"MULTIFRACTAL", SP__SVM_MUSGRAVE_MULTIFRACTAL},
                                     {"FBM", SP__SVM_MUSGRAVE_FBM},
                                     {"HYBRID_MULTIFRACTAL", SP__SVM_MUSGRAVE_HYBRID_MULTIFRACTAL},
                                     {"RIDGED_MULTIFRACTAL", SP__SVM_MUSGRAVE_RIDGED_MULTIFRACTAL},
                                     {"HETERO_TERRAIN", SP__SVM_MUSGRAVE_HETERO_TERRAIN}};
    return SP__SVM_IDENT_LOOKUP(t, id, out);
}

int sp__svm_wave_type_parse(const char *id, int *out)
{
    static const sp__svm_ident t[] = {{"BANDS", SP__SVM_WAVE_BANDS}, {"RINGS", SP__SVM_WAVE_RINGS}};
    return SP__SVM_IDENT_LOOKUP(t, id, out);
}

int sp__svm_wave_bands_direction_parse(const char *id, int *out)
{
    static const sp__svm_ident t[] = {{"X", SP__SVM_WAVE_BANDS_X},
                                     {"Y", SP__SVM_WAVE_BANDS_Y},
                                     {"Z", SP__SVM_WAVE_BANDS_Z},
                                     {"DIAGONAL", SP__SVM_WAVE_BANDS_DIAGONAL}};
    return SP__SVM_IDENT_LOOKUP(t, id, out);
}

int sp__svm_wave_rings_direction_parse(const char *id, int *out)
{
    static const sp__svm_ident t[] = {{"X", SP__SVM_WAVE_RINGS_X},
                                     {"Y", SP__SVM_WAVE_RINGS_Y},
                                     {"Z", SP__SVM_WAVE_RINGS_Z},
                                     {"SPHERICAL", SP__SVM_WAVE_RINGS_SPHERICAL}};
    return SP__SVM_IDENT_LOOKUP(t, id, out);
}

int sp__svm_wave_profile_parse(const char *id, int *out)
{
    static const sp__svm_ident t[] = {
        {"SIN", SP__SVM_WAVE_SIN}, {"SAW", SP__SVM_WAVE_SAW}, {"TRI", SP__SVM_WAVE_TRI}};
    return SP__SVM_IDENT_LOOKUP(t, id, out);
}

int sp__svm_gradient_type_parse(const char *id, int *out)
{
    static const sp__svm_ident t[] = {{"LINEAR", SP__SVM_GRADIENT_LINEAR},
                                     {"QUADRATIC", SP__SVM_GRADIENT_QUADRATIC},
                                     {"EASING", SP__SVM_GRADIENT_EASING},
                                     {"DIAGONAL", SP__SVM_GRADIENT_DIAGONAL},
                                     {"RADIAL", SP__SVM_GRADIENT_RADIAL},
                                     {"QUADRATIC_SPHERE", SP__SVM_GRADIENT_QUADRATIC_SPHERE},
                                     {"SPHERICAL", SP__SVM_GRADIENT_SPHERICAL}};
    return SP__SVM_IDENT_LOOKUP(t, id, out);
}

/* ======================================================================
 * Perlin noise
 * ====================================================================== */

/* Quintic fade 6t^5 - 15t^4 + 10t^3 (the scalar form, for 1D). */
static inline float fade(float t) { return t * t * t * fmaf(t, fmaf(t, 6.0f, -15.0f), 10.0f); }
/* The same polynomial as the SIMD path evaluates it. */
static inline float fade_simd(float t)
{
    float a = fmaf(t, 6.0f, -15.0f);
    float b = fmaf(t, a, 10.0f);
    return (t * t) * (t * b);
}

/* -v when cond is non-zero: a flip of the sign bit, without a branch (the
 * lattice hashes are random: a branch here is mispredicted half the time). */
static inline float negate_if(float v, uint32_t cond)
{
    uint32_t u;
    memcpy(&u, &v, sizeof u);
    u ^= (uint32_t)(cond != 0) << 31;
    memcpy(&v, &u, sizeof v);
    return v;
}

/* Blender's gradient sets: 1D the 16 slopes +-1..8; 2D the 8 (+-1, +-2)
 * combinations; 3D Perlin's 12 cube edges (16 with 4 repeated); 4D the 32
 * edges of the tesseract. */
static inline float grad1(uint32_t hash, float x)
{
    uint32_t h = hash & 15u;
    float g = (float)(1u + (h & 7u));
    return negate_if(g, h & 8u) * x;
}
static inline float grad2(uint32_t hash, float x, float y)
{
    uint32_t h = hash & 7u;
    float u = h < 4 ? x : y;
    float v = 2.0f * (h < 4 ? y : x);
    return negate_if(u, h & 1u) + negate_if(v, h & 2u);
}
static inline float grad3(uint32_t hash, float x, float y, float z)
{
    uint32_t h = hash & 15u;
    float u = h < 8 ? x : y;
    float vt = (h == 12 || h == 14) ? x : z;
    float v = h < 4 ? y : vt;
    return negate_if(u, h & 1u) + negate_if(v, h & 2u);
}
static inline float grad4(uint32_t hash, float x, float y, float z, float w)
{
    uint32_t h = hash & 31u;
    float u = h < 24 ? x : y;
    float v = h < 16 ? y : z;
    float s = h < 8 ? z : w;
    return negate_if(u, h & 1u) + negate_if(v, h & 2u) + negate_if(s, h & 4u);
}

static float perlin_1d(float x)
{
    uint32_t X;
    float fx = floorfrac(x, &X);
    float u = fade(fx);
    return mixf(grad1(sp__hash_uint(X), fx), grad1(sp__hash_uint(X + 1u), fx - 1.0f), u);
}

static float perlin_2d(float x, float y)
{
    uint32_t X, Y;
    float fx = floorfrac(x, &X);
    float fy = floorfrac(y, &Y);
    float u = fade_simd(fx), v = fade_simd(fy);
    float g00 = grad2(sp__hash_uint2(X, Y), fx, fy);
    float g10 = grad2(sp__hash_uint2(X + 1u, Y), fx - 1.0f, fy);
    float g01 = grad2(sp__hash_uint2(X, Y + 1u), fx, fy - 1.0f);
    float g11 = grad2(sp__hash_uint2(X + 1u, Y + 1u), fx - 1.0f, fy - 1.0f);
    return mixf(mixf(g00, g10, u), mixf(g01, g11, u), v);
}

static float perlin_3d(float x, float y, float z)
{
    uint32_t X, Y, Z;
    float fx = floorfrac(x, &X);
    float fy = floorfrac(y, &Y);
    float fz = floorfrac(z, &Z);
    float u = fade_simd(fx), v = fade_simd(fy), w = fade_simd(fz);
    float g[2][2][2]; /* [dz][dy][dx] */
    for (uint32_t dz = 0; dz < 2; dz++)
        for (uint32_t dy = 0; dy < 2; dy++)
            for (uint32_t dx = 0; dx < 2; dx++)
                g[dz][dy][dx] = grad3(sp__hash_uint3(X + dx, Y + dy, Z + dz), fx - (float)dx,
                                      fy - (float)dy, fz - (float)dz);
    float s00 = mixf(g[0][0][0], g[0][0][1], u);
    float s01 = mixf(g[1][0][0], g[1][0][1], u);
    float s10 = mixf(g[0][1][0], g[0][1][1], u);
    float s11 = mixf(g[1][1][0], g[1][1][1], u);
    float t0 = mixf(s00, s10, v);
    float t1 = mixf(s01, s11, v);
    return mixf(t0, t1, w);
}

static float perlin_4d(float x, float y, float z, float w)
{
    uint32_t X, Y, Z, W;
    float fx = floorfrac(x, &X);
    float fy = floorfrac(y, &Y);
    float fz = floorfrac(z, &Z);
    float fw = floorfrac(w, &W);
    float u = fade_simd(fx), v = fade_simd(fy), t = fade_simd(fz), s = fade_simd(fw);
    float r[2];
    for (uint32_t dw = 0; dw < 2; dw++) {
        float g[2][2][2];
        for (uint32_t dz = 0; dz < 2; dz++)
            for (uint32_t dy = 0; dy < 2; dy++)
                for (uint32_t dx = 0; dx < 2; dx++)
                    g[dz][dy][dx] = grad4(sp__hash_uint4(X + dx, Y + dy, Z + dz, W + dw),
                                          fx - (float)dx, fy - (float)dy, fz - (float)dz,
                                          fw - (float)dw);
        float s00 = mixf(g[0][0][0], g[0][0][1], u);
        float s01 = mixf(g[1][0][0], g[1][0][1], u);
        float s10 = mixf(g[0][1][0], g[0][1][1], u);
        float s11 = mixf(g[1][1][0], g[1][1][1], u);
        r[dw] = mixf(mixf(s00, s10, v), mixf(s01, s11, v), t);
    }
    return mixf(r[0], r[1], s);
}

float sp__svm_snoise_1d(float x) { return 0.2500f * ensure_finite(perlin_1d(x)); }
float sp__svm_snoise_2d(float x, float y) { return 0.6616f * ensure_finite(perlin_2d(x, y)); }
float sp__svm_snoise_3d(const float p[3])
{
    return 0.9820f * ensure_finite(perlin_3d(p[0], p[1], p[2]));
}
float sp__svm_snoise_4d(const float p[3], float w)
{
    return 0.8344f * ensure_finite(perlin_4d(p[0], p[1], p[2], w));
}

float sp__svm_noise_1d(float x) { return 0.5f * sp__svm_snoise_1d(x) + 0.5f; }
float sp__svm_noise_2d(float x, float y) { return 0.5f * sp__svm_snoise_2d(x, y) + 0.5f; }
float sp__svm_noise_3d(const float p[3]) { return 0.5f * sp__svm_snoise_3d(p) + 0.5f; }
float sp__svm_noise_4d(const float p[3], float w) { return 0.5f * sp__svm_snoise_4d(p, w) + 0.5f; }

/* Signed noise of an n-dimensional point p[0..n-1] (n = 1..4). */
static inline float snoise_n(const float *p, int n)
{
    switch (n) {
    case 1: return sp__svm_snoise_1d(p[0]);
    case 2: return sp__svm_snoise_2d(p[0], p[1]);
    case 3: return sp__svm_snoise_3d(p);
    default: return sp__svm_snoise_4d(p, p[3]);
    }
}

/* ======================================================================
 * Fractal noise (Noise and Wave textures)
 * ====================================================================== */

static float fractal_noise_n(const float *p, int n, float octaves, float roughness)
{
    float fscale = 1.0f, amp = 1.0f, maxamp = 0.0f, sum = 0.0f;
    float q[4];
    octaves = clampf(octaves, 0.0f, 15.0f);
    roughness = clampf(roughness, 0.0f, 1.0f);
    int count = f2i(octaves);
    for (int i = 0; i <= count; i++) {
        for (int d = 0; d < n; d++)
            q[d] = fscale * p[d];
        float t = 0.5f * snoise_n(q, n) + 0.5f;
        sum += t * amp;
        maxamp += amp;
        amp *= roughness;
        fscale *= 2.0f;
    }
    float rmd = octaves - floorf(octaves);
    if (rmd != 0.0f) {
        for (int d = 0; d < n; d++)
            q[d] = fscale * p[d];
        float t = 0.5f * snoise_n(q, n) + 0.5f;
        float sum2 = sum + t * amp;
        sum /= maxamp;
        sum2 /= maxamp + amp;
        return (1.0f - rmd) * sum + rmd * sum2;
    }
    return sum / maxamp;
}

float sp__svm_fractal_noise_1d(float x, float octaves, float roughness)
{
    return fractal_noise_n(&x, 1, octaves, roughness);
}
float sp__svm_fractal_noise_2d(float x, float y, float octaves, float roughness)
{
    float p[2] = {x, y};
    return fractal_noise_n(p, 2, octaves, roughness);
}
float sp__svm_fractal_noise_3d(const float p[3], float octaves, float roughness)
{
    return fractal_noise_n(p, 3, octaves, roughness);
}
float sp__svm_fractal_noise_4d(const float p[3], float w, float octaves, float roughness)
{
    float q[4] = {p[0], p[1], p[2], w};
    return fractal_noise_n(q, 4, octaves, roughness);
}

/* ======================================================================
 * Noise Texture
 * ====================================================================== */

/* Blender's seed offsets, each component in [100, 200]: 1D hashes the seed
 * alone, 2D-4D hash (seed, component index). */
static inline float random_offset(float seed, int n, int d)
{
    if (n == 1)
        return 100.0f + sp__hash_float_to_float(seed) * 100.0f;
    return 100.0f + sp__hash_float2_to_float(seed, (float)d) * 100.0f;
}

void sp__svm_tex_noise(int dims, const float co[3], float w, float scale, float detail,
                       float roughness, float distortion, float *fac, float color[3])
{
    int n = (dims >= 1 && dims <= 4) ? dims : 3;
    float p[4];
    if (n == 1) {
        p[0] = w * scale;
    } else {
        for (int d = 0; d < 3; d++)
            p[d] = co[d] * scale;
        p[3] = w * scale;
    }

    if (distortion != 0.0f) {
        float disp[4], q[4];
        for (int k = 0; k < n; k++) {
            for (int d = 0; d < n; d++)
                q[d] = p[d] + random_offset((float)k, n, d);
            disp[k] = snoise_n(q, n);
        }
        for (int d = 0; d < n; d++)
            p[d] += disp[d] * distortion;
    }

    float value = fractal_noise_n(p, n, detail, roughness);
    if (fac)
        *fac = value;
    if (color) {
        float q[4];
        color[0] = value;
        for (int c = 1; c <= 2; c++) {
            float seed = (float)(n + c - 1);
            for (int d = 0; d < n; d++)
                q[d] = p[d] + random_offset(seed, n, d);
            color[c] = fractal_noise_n(q, n, detail, roughness);
        }
    }
}

/* ======================================================================
 * Voronoi
 * ====================================================================== */

/* hash_floatN_to_floatN of a cell (n = 1..4). */
static inline void hash_cell_n(const float *c, int n, float *out)
{
    switch (n) {
    case 1: out[0] = sp__hash_float_to_float(c[0]); break;
    case 2: sp__hash_float2_to_float2(c[0], c[1], out); break;
    case 3: sp__hash_float3_to_float3(c[0], c[1], c[2], out); break;
    default: sp__hash_float4_to_float4(c[0], c[1], c[2], c[3], out); break;
    }
}

/* hash_floatN_to_float3 of a cell (the Color output). */
static inline void hash_cell_color(const float *c, int n, float out[3])
{
    switch (n) {
    case 1: sp__hash_float_to_float3(c[0], out); break;
    case 2: sp__hash_float2_to_float3(c[0], c[1], out); break;
    case 3: sp__hash_float3_to_float3(c[0], c[1], c[2], out); break;
    default: sp__hash_float4_to_float3(c[0], c[1], c[2], c[3], out); break;
    }
}

static inline float dot_n(const float *a, const float *b, int n)
{
    float s = a[0] * b[0];
    for (int d = 1; d < n; d++)
        s += a[d] * b[d];
    return s;
}

static inline float euclid_n(const float *a, const float *b, int n)
{
    float d[4];
    for (int i = 0; i < n; i++)
        d[i] = a[i] - b[i];
    return sqrtf(dot_n(d, d, n));
}

static inline float voronoi_dist(const float *a, const float *b, int n, int metric, float exponent)
{
    if (n == 1)
        return fabsf(b[0] - a[0]);
    switch (metric) {
    case SP__SVM_VORONOI_EUCLIDEAN: return euclid_n(a, b, n);
    case SP__SVM_VORONOI_MANHATTAN: {
        float s = fabsf(a[0] - b[0]);
        for (int i = 1; i < n; i++)
            s += fabsf(a[i] - b[i]);
        return s;
    }
    case SP__SVM_VORONOI_CHEBYCHEV: {
        float s = fabsf(a[0] - b[0]);
        for (int i = 1; i < n; i++)
            s = maxf(s, fabsf(a[i] - b[i]));
        return s;
    }
    case SP__SVM_VORONOI_MINKOWSKI: {
        float s = powf(fabsf(a[0] - b[0]), exponent);
        for (int i = 1; i < n; i++)
            s += powf(fabsf(a[i] - b[i]), exponent);
        return powf(s, 1.0f / exponent);
    }
    default: return 0.0f;
    }
}

/* The k-th cell offset of the (2r+1)^n neighbourhood, x varying fastest (the
 * loop order of Cycles: i innermost, then j, k, u). */
static inline void cell_offset(int k, int n, int r, float *off)
{
    int side = 2 * r + 1;
    for (int d = 0; d < n; d++) {
        off[d] = (float)(k % side - r);
        k /= side;
    }
}

static inline int ipow(int b, int e)
{
    int r = 1;
    while (e-- > 0)
        r *= b;
    return r;
}

typedef struct voronoi_out {
    float distance;
    float color[3];
    float pos[4];
    float radius;
} voronoi_out;

static void voronoi_f1(const float *coord, int n, int metric, float exponent, float randomness,
                       int want_color, voronoi_out *o)
{
    float cell[4], local[4], off[4], h[4], pt[4], c[4];
    for (int d = 0; d < n; d++) {
        cell[d] = floorf(coord[d]);
        local[d] = coord[d] - cell[d];
    }
    float min_dist = 8.0f;
    float target_off[4] = {0, 0, 0, 0}, target_pos[4] = {0, 0, 0, 0};
    int cells = ipow(3, n);
    for (int k = 0; k < cells; k++) {
        cell_offset(k, n, 1, off);
        for (int d = 0; d < n; d++)
            c[d] = cell[d] + off[d];
        hash_cell_n(c, n, h);
        for (int d = 0; d < n; d++)
            pt[d] = off[d] + h[d] * randomness;
        float dist = voronoi_dist(pt, local, n, metric, exponent);
        if (dist < min_dist) {
            min_dist = dist;
            memcpy(target_off, off, sizeof off);
            memcpy(target_pos, pt, sizeof pt);
        }
    }
    o->distance = min_dist;
    if (want_color) {
        for (int d = 0; d < n; d++)
            c[d] = cell[d] + target_off[d];
        hash_cell_color(c, n, o->color);
    }
    for (int d = 0; d < n; d++)
        o->pos[d] = target_pos[d] + cell[d];
}

static void voronoi_smooth_f1(const float *coord, int n, int metric, float exponent,
                              float smoothness, float randomness, int want_color, voronoi_out *o)
{
    float cell[4], local[4], off[4], h[4], pt[4], c[4], cc[3];
    for (int d = 0; d < n; d++) {
        cell[d] = floorf(coord[d]);
        local[d] = coord[d] - cell[d];
    }
    float sdist = 8.0f;
    float scolor[3] = {0, 0, 0}, spos[4] = {0, 0, 0, 0};
    int cells = ipow(5, n);
    for (int k = 0; k < cells; k++) {
        cell_offset(k, n, 2, off);
        for (int d = 0; d < n; d++)
            c[d] = cell[d] + off[d];
        hash_cell_n(c, n, h);
        for (int d = 0; d < n; d++)
            pt[d] = off[d] + h[d] * randomness;
        float dist = voronoi_dist(pt, local, n, metric, exponent);
        float hh = smoothstep01(0.5f + 0.5f * (sdist - dist) / smoothness);
        float corr = smoothness * hh * (1.0f - hh);
        sdist = mixf(sdist, dist, hh) - corr;
        corr /= 1.0f + 3.0f * smoothness;
        if (want_color) {
            hash_cell_color(c, n, cc);
            for (int i = 0; i < 3; i++)
                scolor[i] = mixf(scolor[i], cc[i], hh) - corr;
        }
        for (int d = 0; d < n; d++)
            spos[d] = mixf(spos[d], pt[d], hh) - corr;
    }
    o->distance = sdist;
    memcpy(o->color, scolor, sizeof scolor);
    for (int d = 0; d < n; d++)
        o->pos[d] = cell[d] + spos[d];
}

static void voronoi_f2(const float *coord, int n, int metric, float exponent, float randomness,
                       int want_color, voronoi_out *o)
{
    float cell[4], local[4], off[4], h[4], pt[4], c[4];
    for (int d = 0; d < n; d++) {
        cell[d] = floorf(coord[d]);
        local[d] = coord[d] - cell[d];
    }
    float d1 = 8.0f, d2 = 8.0f;
    float off1[4] = {0, 0, 0, 0}, pos1[4] = {0, 0, 0, 0};
    float off2[4] = {0, 0, 0, 0}, pos2[4] = {0, 0, 0, 0};
    int cells = ipow(3, n);
    for (int k = 0; k < cells; k++) {
        cell_offset(k, n, 1, off);
        for (int d = 0; d < n; d++)
            c[d] = cell[d] + off[d];
        hash_cell_n(c, n, h);
        for (int d = 0; d < n; d++)
            pt[d] = off[d] + h[d] * randomness;
        float dist = voronoi_dist(pt, local, n, metric, exponent);
        if (dist < d1) {
            d2 = d1;
            d1 = dist;
            memcpy(off2, off1, sizeof off1);
            memcpy(off1, off, sizeof off);
            memcpy(pos2, pos1, sizeof pos1);
            memcpy(pos1, pt, sizeof pt);
        } else if (dist < d2) {
            d2 = dist;
            memcpy(off2, off, sizeof off);
            memcpy(pos2, pt, sizeof pt);
        }
    }
    o->distance = d2;
    if (want_color) {
        for (int d = 0; d < n; d++)
            c[d] = cell[d] + off2[d];
        hash_cell_color(c, n, o->color);
    }
    for (int d = 0; d < n; d++)
        o->pos[d] = pos2[d] + cell[d];
}

static float voronoi_distance_to_edge(const float *coord, int n, float randomness)
{
    float cell[4], local[4], off[4], h[4], c[4];
    for (int d = 0; d < n; d++) {
        cell[d] = floorf(coord[d]);
        local[d] = coord[d] - cell[d];
    }
    if (n == 1) {
        float mid = sp__hash_float_to_float(cell[0]) * randomness;
        float left = -1.0f + sp__hash_float_to_float(cell[0] - 1.0f) * randomness;
        float right = 1.0f + sp__hash_float_to_float(cell[0] + 1.0f) * randomness;
        float dl = fabsf((mid + left) / 2.0f - local[0]);
        float dr = fabsf((mid + right) / 2.0f - local[0]);
        return minf(dl, dr);
    }
    int cells = ipow(3, n);
    float to_closest[4] = {0, 0, 0, 0}, v[4];
    float min_dist = 8.0f;
    for (int k = 0; k < cells; k++) {
        cell_offset(k, n, 1, off);
        for (int d = 0; d < n; d++)
            c[d] = cell[d] + off[d];
        hash_cell_n(c, n, h);
        for (int d = 0; d < n; d++)
            v[d] = (off[d] + h[d] * randomness) - local[d];
        float dist = dot_n(v, v, n);
        if (dist < min_dist) {
            min_dist = dist;
            memcpy(to_closest, v, sizeof v);
        }
    }
    min_dist = 8.0f;
    for (int k = 0; k < cells; k++) {
        float perp[4], mid[4];
        cell_offset(k, n, 1, off);
        for (int d = 0; d < n; d++)
            c[d] = cell[d] + off[d];
        hash_cell_n(c, n, h);
        for (int d = 0; d < n; d++) {
            v[d] = (off[d] + h[d] * randomness) - local[d];
            perp[d] = v[d] - to_closest[d];
        }
        float pp = dot_n(perp, perp, n);
        if (pp > 0.0001f) {
            float len = sqrtf(pp);
            for (int d = 0; d < n; d++) {
                mid[d] = (to_closest[d] + v[d]) / 2.0f;
                perp[d] = perp[d] / len;
            }
            min_dist = minf(min_dist, dot_n(mid, perp, n));
        }
    }
    return min_dist;
}

static float voronoi_n_sphere_radius(const float *coord, int n, float randomness)
{
    float cell[4], local[4], off[4], h[4], pt[4], c[4];
    for (int d = 0; d < n; d++) {
        cell[d] = floorf(coord[d]);
        local[d] = coord[d] - cell[d];
    }
    int cells = ipow(3, n);
    float closest[4] = {0, 0, 0, 0}, closest_off[4] = {0, 0, 0, 0};
    float min_dist = 8.0f;
    for (int k = 0; k < cells; k++) {
        cell_offset(k, n, 1, off);
        for (int d = 0; d < n; d++)
            c[d] = cell[d] + off[d];
        hash_cell_n(c, n, h);
        for (int d = 0; d < n; d++)
            pt[d] = off[d] + h[d] * randomness;
        float dist = n == 1 ? fabsf(pt[0] - local[0]) : euclid_n(pt, local, n);
        if (dist < min_dist) {
            min_dist = dist;
            memcpy(closest, pt, sizeof pt);
            memcpy(closest_off, off, sizeof off);
        }
    }
    min_dist = 8.0f;
    float cc[4] = {0, 0, 0, 0};
    for (int k = 0; k < cells; k++) {
        cell_offset(k, n, 1, off);
        int centre = 1;
        for (int d = 0; d < n; d++)
            centre &= off[d] == 0.0f;
        if (centre)
            continue;
        for (int d = 0; d < n; d++) {
            off[d] += closest_off[d];
            c[d] = cell[d] + off[d];
        }
        hash_cell_n(c, n, h);
        for (int d = 0; d < n; d++)
            pt[d] = off[d] + h[d] * randomness;
        float dist = n == 1 ? fabsf(closest[0] - pt[0]) : euclid_n(closest, pt, n);
        if (dist < min_dist) {
            min_dist = dist;
            memcpy(cc, pt, sizeof pt);
        }
    }
    float r = n == 1 ? fabsf(cc[0] - closest[0]) : euclid_n(cc, closest, n);
    return r / 2.0f;
}

void sp__svm_tex_voronoi(int dims, int feature, int metric, const float co[3], float w,
                         float scale, float smoothness, float exponent, float randomness,
                         float *distance, float color[3], float position[3], float *out_w,
                         float *radius)
{
    int n = (dims >= 1 && dims <= 4) ? dims : 3;
    randomness = clampf(randomness, 0.0f, 1.0f);
    smoothness = clampf(smoothness / 2.0f, 0.0f, 0.5f);

    float coord[4];
    if (n == 1) {
        coord[0] = w * scale;
    } else {
        for (int d = 0; d < 3; d++)
            coord[d] = co[d] * scale;
        coord[3] = w * scale;
    }

    voronoi_out o;
    memset(&o, 0, sizeof o);
    int want_color = color != NULL;
    switch (feature) {
    case SP__SVM_VORONOI_F1:
        voronoi_f1(coord, n, metric, exponent, randomness, want_color, &o);
        break;
    case SP__SVM_VORONOI_SMOOTH_F1:
        voronoi_smooth_f1(coord, n, metric, exponent, smoothness, randomness, want_color, &o);
        break;
    case SP__SVM_VORONOI_F2:
        voronoi_f2(coord, n, metric, exponent, randomness, want_color, &o);
        break;
    case SP__SVM_VORONOI_DISTANCE_TO_EDGE:
        o.distance = voronoi_distance_to_edge(coord, n, randomness);
        break;
    case SP__SVM_VORONOI_N_SPHERE_RADIUS:
        o.radius = voronoi_n_sphere_radius(coord, n, randomness);
        break;
    default: break;
    }

    float pos[3] = {0, 0, 0}, wo = 0.0f;
    /* 2D and 4D multiply by the reciprocal, 1D and 3D divide, as Blender's
     * binary does (see the top of the file) */
    float inv = scale != 0.0f ? 1.0f / scale : 0.0f;
    if (n == 1) {
        wo = safe_divide(o.pos[0], scale);
    } else {
        for (int d = 0; d < n && d < 3; d++)
            pos[d] = n == 3 ? safe_divide(o.pos[d], scale) : o.pos[d] * inv;
        if (n == 4)
            wo = o.pos[3] * inv;
    }
    if (distance)
        *distance = o.distance;
    if (color)
        memcpy(color, o.color, sizeof o.color);
    if (position)
        memcpy(position, pos, sizeof pos);
    if (out_w)
        *out_w = wo;
    if (radius)
        *radius = o.radius;
}

/* ======================================================================
 * Musgrave
 * ====================================================================== */

static inline void scale_n(float *p, int n, float s)
{
    for (int d = 0; d < n; d++)
        p[d] *= s;
}

static float musgrave_fbm(float *p, int n, float H, float lac, float octaves)
{
    float value = 0.0f, pwr = 1.0f, pwHL = powf(lac, -H);
    int count = f2i(octaves);
    for (int i = 0; i < count; i++) {
        value += snoise_n(p, n) * pwr;
        pwr *= pwHL;
        scale_n(p, n, lac);
    }
    float rmd = octaves - floorf(octaves);
    if (rmd != 0.0f)
        value += rmd * snoise_n(p, n) * pwr;
    return value;
}

static float musgrave_multi_fractal(float *p, int n, float H, float lac, float octaves)
{
    float value = 1.0f, pwr = 1.0f, pwHL = powf(lac, -H);
    int count = f2i(octaves);
    for (int i = 0; i < count; i++) {
        value *= (pwr * snoise_n(p, n) + 1.0f);
        pwr *= pwHL;
        scale_n(p, n, lac);
    }
    float rmd = octaves - floorf(octaves);
    if (rmd != 0.0f)
        value *= (rmd * pwr * snoise_n(p, n) + 1.0f);
    return value;
}

static float musgrave_hetero_terrain(float *p, int n, float H, float lac, float octaves,
                                     float offset)
{
    float pwHL = powf(lac, -H), pwr = pwHL;
    float value = offset + snoise_n(p, n);
    scale_n(p, n, lac);
    int count = f2i(octaves);
    for (int i = 1; i < count; i++) {
        float inc = (snoise_n(p, n) + offset) * pwr * value;
        value += inc;
        pwr *= pwHL;
        scale_n(p, n, lac);
    }
    float rmd = octaves - floorf(octaves);
    if (rmd != 0.0f) {
        float inc = (snoise_n(p, n) + offset) * pwr * value;
        value += rmd * inc;
    }
    return value;
}

static float musgrave_hybrid_multi_fractal(float *p, int n, float H, float lac, float octaves,
                                           float offset, float gain)
{
    float pwHL = powf(lac, -H);
    float pwr = 1.0f, value = 0.0f, weight = 1.0f;
    int count = f2i(octaves);
    for (int i = 0; weight > 0.001f && i < count; i++) {
        if (weight > 1.0f)
            weight = 1.0f;
        float signal = (snoise_n(p, n) + offset) * pwr;
        pwr *= pwHL;
        value += weight * signal;
        weight *= gain * signal;
        scale_n(p, n, lac);
    }
    float rmd = octaves - floorf(octaves);
    if (rmd != 0.0f && weight > 0.001f) {
        if (weight > 1.0f)
            weight = 1.0f;
        float signal = (snoise_n(p, n) + offset) * pwr;
        value += rmd * weight * signal;
    }
    return value;
}

static float musgrave_ridged_multi_fractal(float *p, int n, float H, float lac, float octaves,
                                           float offset, float gain)
{
    float pwHL = powf(lac, -H), pwr = pwHL;
    float signal = offset - fabsf(snoise_n(p, n));
    signal *= signal;
    float value = signal, weight = 1.0f;
    int count = f2i(octaves);
    for (int i = 1; i < count; i++) {
        scale_n(p, n, lac);
        weight = saturatef(signal * gain);
        signal = offset - fabsf(snoise_n(p, n));
        signal *= signal;
        signal *= weight;
        value += signal * pwr;
        pwr *= pwHL;
    }
    return value;
}

float sp__svm_tex_musgrave(int dims, int type, const float co[3], float w, float scale,
                           float detail, float dimension, float lacunarity, float offset,
                           float gain)
{
    int n = (dims >= 1 && dims <= 4) ? dims : 3;
    dimension = maxf(dimension, 1e-5f);
    detail = clampf(detail, 0.0f, 15.0f);
    lacunarity = maxf(lacunarity, 1e-5f);
    float p[4];
    if (n == 1) {
        p[0] = w * scale;
    } else {
        for (int d = 0; d < 3; d++)
            p[d] = co[d] * scale;
        p[3] = w * scale;
    }
    switch (type) {
    case SP__SVM_MUSGRAVE_MULTIFRACTAL:
        return musgrave_multi_fractal(p, n, dimension, lacunarity, detail);
    case SP__SVM_MUSGRAVE_FBM: return musgrave_fbm(p, n, dimension, lacunarity, detail);
    case SP__SVM_MUSGRAVE_HYBRID_MULTIFRACTAL:
        return musgrave_hybrid_multi_fractal(p, n, dimension, lacunarity, detail, offset, gain);
    case SP__SVM_MUSGRAVE_RIDGED_MULTIFRACTAL:
        return musgrave_ridged_multi_fractal(p, n, dimension, lacunarity, detail, offset, gain);
    case SP__SVM_MUSGRAVE_HETERO_TERRAIN:
        return musgrave_hetero_terrain(p, n, dimension, lacunarity, detail, offset);
    default: return 0.0f;
    }
}

/* ======================================================================
 * Wave
 * ====================================================================== */

void sp__svm_tex_wave(int wave_type, int bands_direction, int rings_direction, int profile,
                      const float co[3], float scale, float distortion, float detail,
                      float detail_scale, float detail_roughness, float phase_offset,
                      float color[3], float *fac)
{
    float p[3];
    for (int d = 0; d < 3; d++)
        p[d] = fmaf(co[d], scale, 0.000001f) * 0.999999f; /* off unit coordinates; fused */

    float n;
    if (wave_type == SP__SVM_WAVE_BANDS) {
        switch (bands_direction) {
        case SP__SVM_WAVE_BANDS_X: n = p[0] * 20.0f; break;
        case SP__SVM_WAVE_BANDS_Y: n = p[1] * 20.0f; break;
        case SP__SVM_WAVE_BANDS_Z: n = p[2] * 20.0f; break;
        default: n = (p[0] + p[1] + p[2]) * 10.0f; break;
        }
    } else {
        float rp[3] = {p[0], p[1], p[2]};
        switch (rings_direction) {
        case SP__SVM_WAVE_RINGS_X: rp[0] = 0.0f; break;
        case SP__SVM_WAVE_RINGS_Y: rp[1] = 0.0f; break;
        case SP__SVM_WAVE_RINGS_Z: rp[2] = 0.0f; break;
        default: break;
        }
        n = sqrtf(rp[0] * rp[0] + rp[1] * rp[1] + rp[2] * rp[2]) * 20.0f;
    }
    n += phase_offset;
    if (distortion != 0.0f) {
        float q[3] = {p[0] * detail_scale, p[1] * detail_scale, p[2] * detail_scale};
        float fn = fractal_noise_n(q, 3, detail, detail_roughness) * 2.0f - 1.0f;
        n += distortion * fn;
    }

    float f;
    if (profile == SP__SVM_WAVE_SIN) {
        f = 0.5f + 0.5f * sinf(n - SP__M_PI_2_F);
    } else if (profile == SP__SVM_WAVE_SAW) {
        n /= SP__M_2PI_F;
        f = n - floorf(n);
    } else {
        n /= SP__M_2PI_F;
        f = fabsf(n - floorf(n + 0.5f)) * 2.0f;
    }
    if (fac)
        *fac = f;
    if (color)
        color[0] = color[1] = color[2] = f;
}

/* ======================================================================
 * Magic
 * ====================================================================== */

void sp__svm_tex_magic(int depth, const float co[3], float scale, float distortion,
                       float color[3], float *fac)
{
    /* Cycles wraps each coordinate into (-2pi, 2pi) before scaling. */
    float px = fmodf(co[0], SP__M_2PI_F);
    float py = fmodf(co[1], SP__M_2PI_F);
    float pz = fmodf(co[2], SP__M_2PI_F);

    float x = sinf((px + py + pz) * 5.0f * scale);
    float y = cosf((-px + py - pz) * 5.0f * scale);
    float z = -cosf((-px - py + pz) * 5.0f * scale);
    const float d = distortion;

    if (depth > 0) {
        x *= d;
        y *= d;
        z *= d;
        y = -cosf(x - y + z) * d;
        if (depth > 1) {
            x = cosf(x - y - z) * d;
            if (depth > 2) {
                z = sinf(-x - y - z) * d;
                if (depth > 3) {
                    x = -cosf(-x + y - z) * d;
                    if (depth > 4) {
                        y = -sinf(-x + y + z) * d;
                        if (depth > 5) {
                            y = -cosf(-x + y + z) * d;
                            if (depth > 6) {
                                x = cosf(x + y + z) * d;
                                if (depth > 7) {
                                    z = sinf(x + y - z) * d;
                                    if (depth > 8) {
                                        x = -cosf(-x - y + z) * d;
                                        if (depth > 9)
                                            y = -sinf(x - y + z) * d;
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    if (d != 0.0f) {
        float d2 = d * 2.0f;
        x /= d2;
        y /= d2;
        z /= d2;
    }
    float c[3] = {0.5f - x, 0.5f - y, 0.5f - z};
    if (color)
        memcpy(color, c, sizeof c);
    if (fac)
        *fac = (c[0] + c[1] + c[2]) * (1.0f / 3.0f);
}

/* ======================================================================
 * Brick
 * ====================================================================== */

/* Blender's integer noise for the brick tint, in [0, 1). */
static inline float brick_noise(uint32_t n)
{
    uint32_t nn;
    n = (n + 1013u) & 0x7fffffffu;
    n = (n >> 13) ^ n;
    nn = (n * (n * n * 60493u + 19990303u) + 1376312589u) & 0x7fffffffu;
    return 0.5f * ((float)nn / 1073741824.0f);
}

/* C's a % b, but 0 for b == -1 (where INT_MIN % -1 would trap; Blender's
 * frequencies are >= 1 anyway). */
static inline int imod(int a, int b) { return b == -1 ? 0 : a % b; }

void sp__svm_tex_brick(float offset_amount, int offset_frequency, float squash_amount,
                       int squash_frequency, const float co[3], const float color1[3],
                       const float color2[3], const float mortar[3], float scale,
                       float mortar_size, float mortar_smooth, float bias, float brick_width,
                       float row_height, float color[3], float *fac)
{
    float p[3] = {co[0] * scale, co[1] * scale, co[2] * scale};
    float offset = 0.0f;

    int rownum = f2i(floorf(p[1] / row_height));
    if (offset_frequency && squash_frequency) {
        brick_width *= imod(rownum, squash_frequency) ? 1.0f : squash_amount;
        offset = imod(rownum, offset_frequency) ? 0.0f : (brick_width * offset_amount);
    }
    int bricknum = f2i(floorf((p[0] + offset) / brick_width));
    float x = (p[0] + offset) - brick_width * (float)bricknum;
    float y = p[1] - row_height * (float)rownum;

    float tint = saturatef(
        brick_noise(((uint32_t)rownum << 16) + ((uint32_t)bricknum & 0xFFFFu)) + bias);
    float min_dist = minf(minf(x, y), minf(brick_width - x, row_height - y));

    float f;
    if (min_dist >= mortar_size) {
        f = 0.0f;
    } else if (mortar_smooth == 0.0f) {
        f = 1.0f;
    } else {
        min_dist = 1.0f - min_dist / mortar_size;
        if (min_dist < mortar_smooth) {
            float t = min_dist / mortar_smooth, tt = t * t;
            f = 3.0f * tt - 2.0f * tt * t;
        } else {
            f = 1.0f;
        }
    }

    if (color) {
        float c1[3] = {color1[0], color1[1], color1[2]};
        if (f != 1.0f) {
            float facm = 1.0f - tint;
            for (int i = 0; i < 3; i++)
                c1[i] = facm * color1[i] + tint * color2[i];
        }
        for (int i = 0; i < 3; i++)
            color[i] = c1[i] * (1.0f - f) + mortar[i] * f;
    }
    if (fac)
        *fac = f;
}

/* ======================================================================
 * Checker
 * ====================================================================== */

static inline int iabs_wrap(int v) { return v < 0 ? (int)(0u - (unsigned)v) : v; }

void sp__svm_tex_checker(const float co[3], const float color1[3], const float color2[3],
                         float scale, float color[3], float *fac)
{
    int xi[3];
    for (int d = 0; d < 3; d++) {
        float v = (co[d] * scale + 0.000001f) * 0.999999f; /* off unit coordinates */
        xi[d] = iabs_wrap(f2i(floorf(v)));
    }
    float f = ((xi[0] % 2 == xi[1] % 2) == (xi[2] % 2)) ? 1.0f : 0.0f;
    if (color)
        memcpy(color, f == 1.0f ? color1 : color2, 3 * sizeof(float));
    if (fac)
        *fac = f;
}

/* ======================================================================
 * Gradient
 * ====================================================================== */

void sp__svm_tex_gradient(int type, const float co[3], float color[3], float *fac)
{
    float x = co[0], y = co[1], z = co[2], f;
    switch (type) {
    case SP__SVM_GRADIENT_LINEAR: f = x; break;
    case SP__SVM_GRADIENT_QUADRATIC: {
        float r = maxf(x, 0.0f);
        f = r * r;
        break;
    }
    case SP__SVM_GRADIENT_EASING: {
        float r = minf(maxf(x, 0.0f), 1.0f), t = r * r;
        f = 3.0f * t - 2.0f * t * r;
        break;
    }
    case SP__SVM_GRADIENT_DIAGONAL: f = (x + y) * 0.5f; break;
    case SP__SVM_GRADIENT_RADIAL: f = atan2f(y, x) / SP__M_2PI_F + 0.5f; break;
    case SP__SVM_GRADIENT_QUADRATIC_SPHERE:
    case SP__SVM_GRADIENT_SPHERICAL: {
        /* 0.999999: exactly 0 on the unit sphere, as in Cycles */
        float r = maxf(0.999999f - sqrtf(x * x + y * y + z * z), 0.0f);
        f = type == SP__SVM_GRADIENT_SPHERICAL ? r : r * r;
        break;
    }
    default: f = 0.0f; break;
    }
    f = saturatef(f);
    if (fac)
        *fac = f;
    if (color)
        color[0] = color[1] = color[2] = f;
}

/* ======================================================================
 * White Noise
 * ====================================================================== */

void sp__svm_tex_white_noise(int dims, const float co[3], float w, float *value, float color[3])
{
    switch (dims) {
    case SP__SVM_DIM_1D:
        if (value)
            *value = sp__hash_float_to_float(w);
        if (color)
            sp__hash_float_to_float3(w, color);
        break;
    case SP__SVM_DIM_2D:
        if (value)
            *value = sp__hash_float2_to_float(co[0], co[1]);
        if (color)
            sp__hash_float2_to_float3(co[0], co[1], color);
        break;
    case SP__SVM_DIM_4D:
        if (value)
            *value = sp__hash_float4_to_float(co[0], co[1], co[2], w);
        if (color)
            sp__hash_float4_to_float3(co[0], co[1], co[2], w, color);
        break;
    default:
        if (value)
            *value = sp__hash_float3_to_float(co[0], co[1], co[2]);
        if (color)
            sp__hash_float3_to_float3(co[0], co[1], co[2], color);
        break;
    }
}
