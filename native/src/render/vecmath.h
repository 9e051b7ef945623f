/*
 * vecmath.h - small vector math for the renderer: float3, affine 3x4
 * transforms, orthonormal frames.  Header-only, static inline, no state.
 * Conventions: right-handed, Z up, metres; matrices are row-major and act on
 * column vectors (p' = M p), as in the scene description.
 */
#ifndef SP_VECMATH_H
#define SP_VECMATH_H

#include <math.h>

#define SP__PI 3.14159265358979323846f
#define SP__INV_PI 0.31830988618379067154f
#define SP__INV_2PI 0.15915494309189533577f

/* fmaxf and fminf, inline (the libm calls are not inlined without
 * -ffinite-math-only): the same results, NaN operands included (the other
 * operand is returned), as glibc's. */
static inline float sp__fmaxf(float a, float b)
{
    return (a >= b || isnan(b)) ? a : b;
}
static inline float sp__fminf(float a, float b)
{
    return (a <= b || isnan(b)) ? a : b;
}

typedef struct sp__v3 {
    float x, y, z;
} sp__v3;

static inline sp__v3 sp__v3_make(float x, float y, float z)
{
    sp__v3 r = {x, y, z};
    return r;
}
static inline sp__v3 sp__v3_add(sp__v3 a, sp__v3 b) { return sp__v3_make(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline sp__v3 sp__v3_sub(sp__v3 a, sp__v3 b) { return sp__v3_make(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline sp__v3 sp__v3_mul(sp__v3 a, sp__v3 b) { return sp__v3_make(a.x * b.x, a.y * b.y, a.z * b.z); }
static inline sp__v3 sp__v3_scale(sp__v3 a, float s) { return sp__v3_make(a.x * s, a.y * s, a.z * s); }
static inline sp__v3 sp__v3_neg(sp__v3 a) { return sp__v3_make(-a.x, -a.y, -a.z); }
static inline float sp__v3_dot(sp__v3 a, sp__v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline sp__v3 sp__v3_cross(sp__v3 a, sp__v3 b)
{
    return sp__v3_make(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline float sp__v3_length(sp__v3 a) { return sqrtf(sp__v3_dot(a, a)); }
static inline sp__v3 sp__v3_normalize(sp__v3 a)
{
    float l = sp__v3_length(a);
    return l > 0 ? sp__v3_scale(a, 1.0f / l) : a;
}
static inline sp__v3 sp__v3_lerp(sp__v3 a, sp__v3 b, float t)
{
    return sp__v3_add(sp__v3_scale(a, 1.0f - t), sp__v3_scale(b, t));
}
static inline float sp__v3_max_component(sp__v3 a)
{
    return sp__fmaxf(a.x, sp__fmaxf(a.y, a.z));
}
/* Rec. 709 / sRGB luminance of a linear RGB color. */
static inline float sp__luminance(sp__v3 c)
{
    return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
}

/* An affine transform: the top 3 rows of a row-major 4x4 matrix. */
typedef struct sp__xform {
    float m[12];
} sp__xform;

static inline sp__v3 sp__xform_point(const sp__xform *t, sp__v3 p)
{
    const float *m = t->m;
    return sp__v3_make(m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3],
                       m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
                       m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]);
}
static inline sp__v3 sp__xform_vector(const sp__xform *t, sp__v3 v)
{
    const float *m = t->m;
    return sp__v3_make(m[0] * v.x + m[1] * v.y + m[2] * v.z,
                       m[4] * v.x + m[5] * v.y + m[6] * v.z,
                       m[8] * v.x + m[9] * v.y + m[10] * v.z);
}
/* Normals transform with the inverse transpose: pass the inverse. */
static inline sp__v3 sp__xform_normal(const sp__xform *inverse, sp__v3 n)
{
    const float *m = inverse->m;
    return sp__v3_make(m[0] * n.x + m[4] * n.y + m[8] * n.z,
                       m[1] * n.x + m[5] * n.y + m[9] * n.z,
                       m[2] * n.x + m[6] * n.y + m[10] * n.z);
}
/* The inverse of an affine transform; 0 when singular. */
static inline int sp__xform_inverse(const sp__xform *t, sp__xform *out)
{
    const float *m = t->m;
    float a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9], i = m[10];
    float A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
    float det = a * A + b * B + c * C;
    if (det == 0.0f || !isfinite(det))
        return 0;
    float inv = 1.0f / det;
    float r[9] = {A * inv, -(b * i - c * h) * inv, (b * f - c * e) * inv,
                  B * inv, (a * i - c * g) * inv, -(a * f - c * d) * inv,
                  C * inv, -(a * h - b * g) * inv, (a * e - b * d) * inv};
    float *o = out->m;
    for (int k = 0; k < 3; k++) {
        o[k * 4 + 0] = r[k * 3 + 0];
        o[k * 4 + 1] = r[k * 3 + 1];
        o[k * 4 + 2] = r[k * 3 + 2];
        o[k * 4 + 3] = -(r[k * 3 + 0] * m[3] + r[k * 3 + 1] * m[7] + r[k * 3 + 2] * m[11]);
    }
    return 1;
}

/* An orthonormal frame (t, b, n) around the unit normal n (Duff et al. 2017,
 * "Building an Orthonormal Basis, Revisited"). */
typedef struct sp__frame {
    sp__v3 t, b, n;
} sp__frame;

static inline sp__frame sp__frame_from_normal(sp__v3 n)
{
    float sign = copysignf(1.0f, n.z);
    float a = -1.0f / (sign + n.z);
    float b = n.x * n.y * a;
    sp__frame f;
    f.t = sp__v3_make(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
    f.b = sp__v3_make(b, sign + n.y * n.y * a, -n.y);
    f.n = n;
    return f;
}
static inline sp__v3 sp__frame_to_local(const sp__frame *f, sp__v3 v)
{
    return sp__v3_make(sp__v3_dot(v, f->t), sp__v3_dot(v, f->b), sp__v3_dot(v, f->n));
}
static inline sp__v3 sp__frame_to_world(const sp__frame *f, sp__v3 v)
{
    return sp__v3_add(sp__v3_add(sp__v3_scale(f->t, v.x), sp__v3_scale(f->b, v.y)),
                      sp__v3_scale(f->n, v.z));
}

#endif
