/*
 * svm.c - the shader VM (svm.h): runs a program (compile.h) at a shading
 * point.  Input nodes follow Cycles 3.4's svm_node_tex_coord,
 * svm_node_geometry, svm_node_layer_weight, svm_node_fresnel,
 * svm_node_light_path, svm_node_object_info, svm_node_normal_map,
 * svm_node_set_bump, svm_node_displacement and svm_node_vector_transform;
 * converter, colour and texture nodes call node_math.h, node_color.h and
 * tex_procedural.h.
 */
#include <math.h>
#include <string.h>

#include "render/bsdf.h"
#include "render/shader/hash.h"
#include "render/shader/node_color.h"
#include "render/shader/node_math.h"
#include "render/shader/svm.h"
#include "render/shader/svm_ops.h"
#include "render/shader/tex_procedural.h"

static const float zeros[16] = {0};

typedef struct vm {
    float *r;
    const float *k;
    const sp__program *p;
    const sp__svm_ctx *c;
    /* evaluation points: 0 the hit, 1 and 2 the bump offsets */
    sp__v3 P[3], Pobj[3];
    float uv[3][2];
    int have[3];
    int cur;
    int n_changed;           /* SET_N ran */
    sp__svm_result *res;
} vm;

static inline const float *X(const vm *m, uint16_t o)
{
    if (o == SP__SVM_NONE)
        return zeros;
    return (o & SP__SVM_CONST) ? m->k + (o & ~SP__SVM_CONST) : m->r + o;
}

#define F(i) (*X(m, ins->in[i]))
#define V(i) v3(X(m, ins->in[i]))
static inline sp__v3 v3(const float *p) { return sp__v3_make(p[0], p[1], p[2]); }

static inline void outf(vm *m, const sp__svm_insn *ins, int k, float v)
{
    if (ins->out[k] != SP__SVM_NONE)
        m->r[ins->out[k]] = v;
}

static inline void outv(vm *m, const sp__svm_insn *ins, int k, sp__v3 v)
{
    if (ins->out[k] != SP__SVM_NONE) {
        float *d = m->r + ins->out[k];
        d[0] = v.x;
        d[1] = v.y;
        d[2] = v.z;
    }
}

static inline void outc(vm *m, const sp__svm_insn *ins, int k, sp__v3 v, float a)
{
    if (ins->out[k] != SP__SVM_NONE) {
        float *d = m->r + ins->out[k];
        d[0] = v.x;
        d[1] = v.y;
        d[2] = v.z;
        d[3] = a;
    }
}

static inline void outa(vm *m, const sp__svm_insn *ins, int k, const float *v, int n)
{
    if (ins->out[k] != SP__SVM_NONE)
        memcpy(m->r + ins->out[k], v, (size_t)n * sizeof *v);
}

static float clamp01(float x) { return x < 0 ? 0 : x > 1 ? 1 : x; }

/* --- the pure nodes (also run at compile time) ------------------------------ */

static void run_convert(vm *m, const sp__svm_insn *ins)
{
    const float *a = X(m, ins->in[0]);
    int from = ins->ip[0], to = ins->ip[1];
    float o[4] = {0, 0, 0, 1};
    if (to == SP__SOCK_FLOAT) {
        o[0] = from == SP__SOCK_COLOR ? sp__svm_color_to_float(v3(a)) : sp__svm_vector_to_float(v3(a));
    } else if (from == SP__SOCK_FLOAT) {
        o[0] = o[1] = o[2] = a[0];
    } else {
        o[0] = a[0];
        o[1] = a[1];
        o[2] = a[2];
    }
    outa(m, ins, 0, o, to == SP__SOCK_COLOR ? 4 : to == SP__SOCK_VECTOR ? 3 : 1);
}

static int run_pure_op(vm *m, const sp__svm_insn *ins)
{
    const sp__program *p = m->p;
    float col[3], f, pos[3], w, rad;
    switch ((sp__svm_op)ins->op) {
    case SP__OP_CONVERT:
        run_convert(m, ins);
        return 1;
    case SP__OP_TEX_NOISE:
        sp__svm_tex_noise(ins->ip[0], X(m, ins->in[0]), F(1), F(2), F(3), F(4), F(5), &f,
                          ins->out[1] != SP__SVM_NONE ? col : NULL);
        outf(m, ins, 0, f);
        outc(m, ins, 1, v3(col), 1);
        return 1;
    case SP__OP_TEX_VORONOI:
        sp__svm_tex_voronoi(ins->ip[0], ins->ip[1], ins->ip[2], X(m, ins->in[0]), F(1), F(2), F(3),
                            F(4), F(5), &f, ins->out[1] != SP__SVM_NONE ? col : NULL, pos, &w, &rad);
        outf(m, ins, 0, f);
        outc(m, ins, 1, v3(col), 1);
        outv(m, ins, 2, v3(pos));
        outf(m, ins, 3, w);
        outf(m, ins, 4, rad);
        return 1;
    case SP__OP_TEX_MUSGRAVE:
        outf(m, ins, 0, sp__svm_tex_musgrave(ins->ip[0], ins->ip[1], X(m, ins->in[0]), F(1), F(2),
                                             F(3), F(4), F(5), F(6), F(7)));
        return 1;
    case SP__OP_TEX_WAVE:
        sp__svm_tex_wave(ins->ip[0], ins->ip[1], ins->ip[2], ins->ip[3], X(m, ins->in[0]), F(1),
                         F(2), F(3), F(4), F(5), F(6), col, &f);
        outc(m, ins, 0, v3(col), 1);
        outf(m, ins, 1, f);
        return 1;
    case SP__OP_TEX_MAGIC:
        sp__svm_tex_magic(ins->ip[0], X(m, ins->in[0]), F(1), F(2), col, &f);
        outc(m, ins, 0, v3(col), 1);
        outf(m, ins, 1, f);
        return 1;
    case SP__OP_TEX_BRICK:
        sp__svm_tex_brick(ins->fp[0], ins->ip[0], ins->fp[1], ins->ip[1], X(m, ins->in[0]),
                          X(m, ins->in[1]), X(m, ins->in[2]), X(m, ins->in[3]), F(4), F(5), F(6),
                          F(7), F(8), F(9), col, &f);
        outc(m, ins, 0, v3(col), 1);
        outf(m, ins, 1, f);
        return 1;
    case SP__OP_TEX_CHECKER:
        sp__svm_tex_checker(X(m, ins->in[0]), X(m, ins->in[1]), X(m, ins->in[2]), F(3), col, &f);
        outc(m, ins, 0, v3(col), 1);
        outf(m, ins, 1, f);
        return 1;
    case SP__OP_TEX_GRADIENT:
        sp__svm_tex_gradient(ins->ip[0], X(m, ins->in[0]), col, &f);
        outc(m, ins, 0, v3(col), 1);
        outf(m, ins, 1, f);
        return 1;
    case SP__OP_TEX_WHITE_NOISE:
        sp__svm_tex_white_noise(ins->ip[0], X(m, ins->in[0]), F(1), &f,
                                ins->out[1] != SP__SVM_NONE ? col : NULL);
        outf(m, ins, 0, f);
        outc(m, ins, 1, v3(col), 1);
        return 1;
    case SP__OP_MATH:
        outf(m, ins, 0, sp__svm_math((sp__svm_math_op)ins->ip[0], F(0), F(1), F(2), ins->ip[1]));
        return 1;
    case SP__OP_VECTOR_MATH: {
        sp__v3 o;
        float val;
        sp__svm_vector_math((sp__svm_vector_math_op)ins->ip[0], V(0), V(1), V(2), F(3), &o, &val);
        outv(m, ins, 0, o);
        outf(m, ins, 1, val);
        return 1;
    }
    case SP__OP_MIX_RGB:
        outc(m, ins, 0, sp__svm_mix_color((sp__svm_mix_blend)ins->ip[0], F(0), V(1), V(2), 1,
                                          ins->ip[1]), 1);
        return 1;
    case SP__OP_MIX: {
        /* 0 Factor_Float 1 Factor_Vector 2 A_Float 3 B_Float 4 A_Vector
         * 5 B_Vector 6 A_Color 7 B_Color */
        int cf = ins->ip[3], cr = ins->ip[4];
        if (ins->ip[0] == SP__SVM_MIX_DATA_FLOAT) {
            float r = sp__svm_mix_float(F(0), F(2), F(3), cf);
            outf(m, ins, 0, r);
        } else if (ins->ip[0] == SP__SVM_MIX_DATA_VECTOR) {
            sp__v3 r = ins->ip[1] == SP__SVM_MIX_FACTOR_NON_UNIFORM
                           ? sp__svm_mix_vector_non_uniform(V(1), V(4), V(5), cf)
                           : sp__svm_mix_vector(F(0), V(4), V(5), cf);
            outv(m, ins, 1, r);
        } else {
            outc(m, ins, 2, sp__svm_mix_color((sp__svm_mix_blend)ins->ip[2], F(0), V(6), V(7), cf, cr),
                 1);
        }
        return 1;
    }
    case SP__OP_COLOR_RAMP: {
        sp__v3 c;
        float a;
        sp__svm_color_ramp(&p->ramps[ins->data], F(0), &c, &a);
        outc(m, ins, 0, c, 1);
        outf(m, ins, 1, a);
        return 1;
    }
    case SP__OP_RGB_CURVE:
        outc(m, ins, 0, sp__svm_rgb_curves(&p->curves[ins->data], F(0), V(1)), X(m, ins->in[1])[3]);
        return 1;
    case SP__OP_VECTOR_CURVE:
        outv(m, ins, 0, sp__svm_vector_curves(&p->curves[ins->data], F(0), V(1)));
        return 1;
    case SP__OP_FLOAT_CURVE:
        outf(m, ins, 0, sp__svm_float_curve(&p->curves[ins->data], F(0), F(1)));
        return 1;
    case SP__OP_MAP_RANGE:
        if (ins->ip[1] == SP__SVM_MAP_RANGE_FLOAT_VECTOR)
            outv(m, ins, 1, sp__svm_map_range_vector((sp__svm_map_range_type)ins->ip[0], V(6), V(7),
                                                     V(8), V(9), V(10), V(11), ins->ip[2]));
        else
            outf(m, ins, 0, sp__svm_map_range((sp__svm_map_range_type)ins->ip[0], F(0), F(1), F(2),
                                              F(3), F(4), F(5), ins->ip[2]));
        return 1;
    case SP__OP_CLAMP:
        outf(m, ins, 0, sp__svm_clamp((sp__svm_clamp_type)ins->ip[0], F(0), F(1), F(2)));
        return 1;
    case SP__OP_SEPARATE_RGB: case SP__OP_SEPARATE_HSV: case SP__OP_SEPARATE_COLOR: {
        int mode = ins->op == SP__OP_SEPARATE_RGB   ? SP__SVM_COLOR_MODE_RGB
                   : ins->op == SP__OP_SEPARATE_HSV ? SP__SVM_COLOR_MODE_HSV
                                                    : ins->ip[0];
        sp__v3 c = sp__svm_separate_color((sp__svm_color_space_mode)mode, V(0));
        outf(m, ins, 0, c.x);
        outf(m, ins, 1, c.y);
        outf(m, ins, 2, c.z);
        return 1;
    }
    case SP__OP_COMBINE_RGB: case SP__OP_COMBINE_HSV: case SP__OP_COMBINE_COLOR: {
        int mode = ins->op == SP__OP_COMBINE_RGB   ? SP__SVM_COLOR_MODE_RGB
                   : ins->op == SP__OP_COMBINE_HSV ? SP__SVM_COLOR_MODE_HSV
                                                   : ins->ip[0];
        outc(m, ins, 0,
             sp__svm_combine_color((sp__svm_color_space_mode)mode, sp__v3_make(F(0), F(1), F(2))), 1);
        return 1;
    }
    case SP__OP_SEPARATE_XYZ:
        outf(m, ins, 0, X(m, ins->in[0])[0]);
        outf(m, ins, 1, X(m, ins->in[0])[1]);
        outf(m, ins, 2, X(m, ins->in[0])[2]);
        return 1;
    case SP__OP_COMBINE_XYZ:
        outv(m, ins, 0, sp__v3_make(F(0), F(1), F(2)));
        return 1;
    case SP__OP_HUE_SAT:
        outc(m, ins, 0, sp__svm_hue_saturation_value(F(0), F(1), F(2), F(3), V(4)),
             X(m, ins->in[4])[3]);
        return 1;
    case SP__OP_BRIGHT_CONTRAST:
        outc(m, ins, 0, sp__svm_bright_contrast(V(0), F(1), F(2)), X(m, ins->in[0])[3]);
        return 1;
    case SP__OP_GAMMA:
        outc(m, ins, 0, sp__svm_gamma(V(0), F(1)), X(m, ins->in[0])[3]);
        return 1;
    case SP__OP_INVERT:
        outc(m, ins, 0, sp__svm_invert(F(0), V(1)), X(m, ins->in[1])[3]);
        return 1;
    case SP__OP_RGB_TO_BW:
        outf(m, ins, 0, sp__svm_rgb_to_bw(V(0)));
        return 1;
    case SP__OP_BLACKBODY:
        outc(m, ins, 0, sp__svm_blackbody(F(0)), 1);
        return 1;
    case SP__OP_WAVELENGTH:
        outc(m, ins, 0, sp__svm_wavelength(F(0)), 1);
        return 1;
    case SP__OP_MAPPING:
        outv(m, ins, 0, sp__svm_mapping((sp__svm_mapping_type)ins->ip[0], V(0), V(1), V(2), V(3)));
        return 1;
    case SP__OP_DISPLACEMENT: {
        /* 0 Height 1 Midlevel 2 Scale 3 Normal; object space: the normal is
         * object space and the result goes back to world (same result for
         * rigid transforms; scaled objects scale the displacement) */
        sp__v3 n = V(3);
        float h = (F(0) - F(1)) * F(2);
        sp__v3 d = sp__v3_scale(n, h);
        if (!ins->ip[0] && m->c) {
            sp__v3 no = sp__v3_normalize(sp__xform_normal(m->c->to_world, n));
            d = sp__xform_vector(m->c->to_world, sp__v3_scale(no, h));
        }
        outv(m, ins, 0, d);
        return 1;
    }
    default:
        return 0;
    }
}

void sp__svm_run_pure(const sp__program *p, const sp__svm_insn *ins, float *r, const float *k)
{
    vm m;
    memset(&m, 0, sizeof m);
    m.r = r;
    m.k = k;
    m.p = p;
    run_pure_op(&m, ins);
}

/* --- shading-point nodes -------------------------------------------------------- */

/* Cycles' make_orthonormals: a unit a orthogonal to n (from (1,1,1) x n, or
 * (-1,1,1) x n when n's components are all equal) and b = n x a. */
static void orthonormals(sp__v3 n, sp__v3 *a, sp__v3 *b)
{
    if (n.x != n.y || n.x != n.z)
        *a = sp__v3_make(n.z - n.y, n.x - n.z, n.y - n.x);
    else
        *a = sp__v3_make(n.z - n.y, n.x + n.z, -n.y - n.x);
    *a = sp__v3_normalize(*a);
    *b = sp__v3_cross(n, *a);
}

/* The bump's evaluation points, as Cycles' compact ray differentials give
 * them: P + w a and P + w b, (a, b) the orthonormals of Ng and w the
 * footprint (bump_step); the UVs move with the point in the triangle's
 * plane (by the UV gradient along the offset). */
static void point_at(vm *m, int k)
{
    const sp__svm_ctx *c = m->c;
    if (!m->have[k]) {
        float s = c->bump_step > 0 ? c->bump_step : 1e-3f;
        sp__v3 a, b;
        orthonormals(c->Ng, &a, &b);
        sp__v3 d = sp__v3_scale(k == 1 ? a : b, s);
        sp__v3 P = sp__v3_add(c->P, d);
        float u = c->uv[0], v = c->uv[1];
        /* d = du dpdu + dv dpdv (least squares in the plane) */
        float g11 = sp__v3_dot(c->dpdu, c->dpdu), g12 = sp__v3_dot(c->dpdu, c->dpdv),
              g22 = sp__v3_dot(c->dpdv, c->dpdv);
        float r1 = sp__v3_dot(c->dpdu, d), r2 = sp__v3_dot(c->dpdv, d);
        float det = g11 * g22 - g12 * g12;
        if (det != 0 && isfinite(det)) {
            u += (g22 * r1 - g12 * r2) / det;
            v += (g11 * r2 - g12 * r1) / det;
        }
        m->P[k] = P;
        m->Pobj[k] = sp__xform_point(c->to_object, P);
        m->uv[k][0] = u;
        m->uv[k][1] = v;
        m->have[k] = 1;
    }
    m->cur = k;
}

static sp__v3 generated(const vm *m, sp__v3 po)
{
    const sp__svm_ctx *c = m->c;
    float g[3], mn[3] = {c->bbox_min.x, c->bbox_min.y, c->bbox_min.z};
    float mx[3] = {c->bbox_max.x, c->bbox_max.y, c->bbox_max.z}, q[3] = {po.x, po.y, po.z};
    for (int i = 0; i < 3; i++) {
        float ctr = 0.5f * (mn[i] + mx[i]), half = 0.5f * (mx[i] - mn[i]);
        if (!(half > 0))
            half = 1.0f; /* Blender's texture space of a flat side */
        g[i] = (q[i] - ctr) / half * 0.5f + 0.5f;
    }
    return sp__v3_make(g[0], g[1], g[2]);
}

/* Cycles' primitive tangent: radial about the object's z through the
 * generated coordinates, made orthogonal to N. */
static sp__v3 radial_tangent(const vm *m, int axis)
{
    const sp__svm_ctx *c = m->c;
    sp__v3 g = generated(m, m->Pobj[m->cur]);
    sp__v3 t = axis == 0   ? sp__v3_make(0, -(g.z - 0.5f), g.y - 0.5f)
               : axis == 1 ? sp__v3_make(-(g.z - 0.5f), 0, g.x - 0.5f)
                           : sp__v3_make(-(g.y - 0.5f), g.x - 0.5f, 0);
    t = sp__xform_normal(c->to_object, t);
    sp__v3 n = v3(m->r + 0);
    return sp__v3_normalize(sp__v3_cross(n, sp__v3_normalize(sp__v3_cross(t, n))));
}

/* The Tangent node's UV map tangent: the interpolated MikkTSpace tangent
 * (object space) through the normal transform, made orthogonal to N as
 * Cycles does it; 0 without tangents. */
static sp__v3 uv_tangent(const vm *m, sp__v3 n)
{
    const sp__svm_ctx *c = m->c;
    sp__v3 t = c->tangent_obj;
    if (t.x == 0 && t.y == 0 && t.z == 0)
        return t;
    t = sp__xform_normal(c->to_object, t);
    return sp__v3_normalize(sp__v3_cross(n, sp__v3_normalize(sp__v3_cross(t, n))));
}

/* Cycles' ensure_valid_reflection (kernel/geom/geom.h, after Schuessler et
 * al. 2017, "Microfacet-based normal mapping"): a mapped normal N whose
 * mirror reflection of I would dip below the surface (below
 * min(0.9 dot(Ng, I), 0.01) against the true normal Ng) is turned towards Ng,
 * in the plane of Ng and N, just far enough; Ng when no such normal exists.
 * Ng and I on the viewer's side, unit. */
static sp__v3 valid_reflection(sp__v3 Ng, sp__v3 I, sp__v3 N)
{
    sp__v3 R = sp__v3_sub(sp__v3_scale(N, 2.0f * sp__v3_dot(N, I)), I);
    float t = sp__fminf(0.9f * sp__v3_dot(Ng, I), 0.01f);
    if (sp__v3_dot(Ng, R) >= t)
        return N;
    /* frame: z = Ng, x = the part of N orthogonal to Ng */
    sp__v3 X = sp__v3_normalize(sp__v3_sub(N, sp__v3_scale(Ng, sp__v3_dot(N, Ng))));
    float ix = sp__v3_dot(I, X), iz = sp__v3_dot(I, Ng);
    float ix2 = ix * ix, iz2 = iz * iz, a = ix2 + iz2;
    /* the new normal (x, z) in that plane solves 2 (x ix + z iz) z - iz = t
     * with x^2 + z^2 = 1: z^2 = (c +- b) / 2a */
    float b = sqrtf(sp__fmaxf(ix2 * (a - t * t), 0.0f));
    float cc = iz * t + a;
    float fac = 0.5f / a, z1 = fac * (b + cc), z2 = fac * (cc - b);
    int ok1 = z1 > 1e-5f && z1 <= 1.0f + 1e-5f, ok2 = z2 > 1e-5f && z2 <= 1.0f + 1e-5f;
    float nx, nz;
    if (ok1 && ok2) {
        float x1 = sqrtf(sp__fmaxf(1.0f - z1, 0.0f)), q1 = sqrtf(sp__fmaxf(z1, 0.0f));
        float x2 = sqrtf(sp__fmaxf(1.0f - z2, 0.0f)), q2 = sqrtf(sp__fmaxf(z2, 0.0f));
        float r1 = 2.0f * (x1 * ix + q1 * iz) * q1 - iz, r2 = 2.0f * (x2 * ix + q2 * iz) * q2 - iz;
        int v1 = r1 >= 1e-5f, v2 = r2 >= 1e-5f;
        int first = v1 && v2 ? r1 < r2 : r1 > r2; /* both: the shallower; else the positive */
        nx = first ? x1 : x2;
        nz = first ? q1 : q2;
    } else if (ok1 || ok2) {
        float z = ok1 ? z1 : z2;
        nx = sqrtf(sp__fmaxf(1.0f - z, 0.0f));
        nz = sqrtf(sp__fmaxf(z, 0.0f));
    } else {
        return Ng;
    }
    return sp__v3_add(sp__v3_scale(X, nx), sp__v3_scale(Ng, nz));
}

/* Cycles' box projection (svm_node_tex_image_box): the object-space normal
 * n picks the planar lookups of the cube's faces and their weights (a
 * single face near the axes, blends of two or three within `blend`). */
static void image_box(const sp__texture *img, int interp, int ext, sp__v3 co, sp__v3 n,
                      float blend, float out[4])
{
    sp__v3 sn = n;
    n = sp__v3_make(fabsf(n.x), fabsf(n.y), fabsf(n.z));
    float sum = n.x + n.y + n.z;
    n = sp__v3_scale(n, 1.0f / sum);
    float wx = 0, wy = 0, wz = 0;
    float limit = 0.5f * (1.0f + blend);
    if (n.x > limit * (n.x + n.y) && n.x > limit * (n.x + n.z)) {
        wx = 1;
    } else if (n.y > limit * (n.x + n.y) && n.y > limit * (n.y + n.z)) {
        wy = 1;
    } else if (n.z > limit * (n.x + n.z) && n.z > limit * (n.y + n.z)) {
        wz = 1;
    } else if (blend > 0) {
        if (n.z < (1.0f - limit) * (n.y + n.x)) {
            wx = clamp01((n.x / (n.x + n.y) - 0.5f * (1.0f - blend)) / blend);
            wy = 1.0f - wx;
        } else if (n.x < (1.0f - limit) * (n.y + n.z)) {
            wy = clamp01((n.y / (n.y + n.z) - 0.5f * (1.0f - blend)) / blend);
            wz = 1.0f - wy;
        } else if (n.y < (1.0f - limit) * (n.x + n.z)) {
            wx = clamp01((n.x / (n.x + n.z) - 0.5f * (1.0f - blend)) / blend);
            wz = 1.0f - wx;
        } else {
            wx = ((2.0f - limit) * n.x + (limit - 1.0f)) / (2.0f * limit - 1.0f);
            wy = ((2.0f - limit) * n.y + (limit - 1.0f)) / (2.0f * limit - 1.0f);
            wz = ((2.0f - limit) * n.z + (limit - 1.0f)) / (2.0f * limit - 1.0f);
        }
    } else {
        wx = 1;
    }
    float acc[4] = {0, 0, 0, 0}, t[4];
    if (wx > 0) {
        sp__texture_sample(img, sn.x < 0 ? 1.0f - co.y : co.y, co.z, interp, ext, t);
        for (int k = 0; k < 4; k++)
            acc[k] += wx * t[k];
    }
    if (wy > 0) {
        sp__texture_sample(img, sn.y > 0 ? 1.0f - co.x : co.x, co.z, interp, ext, t);
        for (int k = 0; k < 4; k++)
            acc[k] += wy * t[k];
    }
    if (wz > 0) {
        sp__texture_sample(img, sn.z > 0 ? 1.0f - co.y : co.y, co.x, interp, ext, t);
        for (int k = 0; k < 4; k++)
            acc[k] += wz * t[k];
    }
    memcpy(out, acc, sizeof acc);
}

/* --- closures --------------------------------------------------------------------- */

static sp__closure_desc *add_closure(vm *m, sp__closure_type t, sp__v3 color, float w,
                                     uint16_t normal_op)
{
    sp__svm_result *res = m->res;
    if (!(w > 0))
        return NULL;
    if (res->closure_count == SP__SVM_MAX_CLOSURES) {
        res->closures_dropped++;
        return NULL;
    }
    sp__closure_desc *d = &res->closures[res->closure_count++];
    memset(d, 0, sizeof *d);
    d->type = t;
    d->weight = sp__v3_scale(color, w);
    d->color = color;
    sp__v3 n = v3(X(m, normal_op == SP__SVM_NONE ? 0 : normal_op));
    float l2 = sp__v3_dot(n, n);
    /* unit normals (the default, Normal Map, Bump) are kept bit for bit */
    d->N = fabsf(l2 - 1.0f) <= 1e-5f ? n : sp__v3_normalize(n);
    d->mapped = (normal_op != 0 && normal_op != SP__SVM_NONE) || m->n_changed;
    d->p.ior = 1.45f;
    return d;
}

static int dist_of(int ip)
{
    return ip == 1 ? SP__MF_BECKMANN : ip == 2 ? SP__MF_SHARP : ip == 3 ? SP__MF_MULTI_GGX : SP__MF_GGX;
}

static void run_closure(vm *m, const sp__svm_insn *ins)
{
    float w = *X(m, ins->weight);
    if (!(w > 0))
        return;
    sp__svm_result *res = m->res;
    sp__closure_desc *d;
    switch ((sp__svm_op)ins->op) {
    case SP__OP_PRINCIPLED: {
        float alpha = clamp01(F(21));
        /* emission: Emission x Emission Strength */
        sp__v3 e = sp__v3_scale(V(19), F(20));
        if (w != 1.0f)
            e = sp__v3_scale(e, w);
        if (e.x != 0 || e.y != 0 || e.z != 0) /* as Cycles: any non-zero weight */
            res->emission = sp__v3_add(res->emission, e);
        if (alpha < 1.0f)
            add_closure(m, SP__CL_TRANSPARENT, sp__v3_make(1, 1, 1), w * (1.0f - alpha), 0);
        d = add_closure(m, SP__CL_PRINCIPLED, sp__v3_make(1, 1, 1), alpha < 1.0f ? w * alpha : w,
                        ins->in[22]);
        if (!d)
            return;
        sp__v3 base = V(0);
        float ss = F(1);
        if (ss > 0) /* subsurface as diffuse of the subsurface colour (documented) */
            base = sp__v3_lerp(base, V(3), clamp01(ss));
        d->p.base_color = base;
        d->p.metallic = F(6);
        d->p.specular = F(7);
        d->p.roughness = F(9);
        d->p.ior = F(16);
        d->p.transmission = F(17);
        d->distribution = (sp__microfacet)dist_of(ins->ip[0]);
        return;
    }
    case SP__OP_DIFFUSE:
        if ((d = add_closure(m, SP__CL_DIFFUSE, V(0), w, ins->in[2])))
            d->p.roughness = F(1);
        return;
    case SP__OP_SUBSURFACE: /* diffuse with the subsurface colour (documented) */
        add_closure(m, SP__CL_DIFFUSE, V(0), w, ins->in[5]);
        return;
    case SP__OP_GLOSSY:
        if ((d = add_closure(m, SP__CL_GLOSSY, V(0), w, ins->in[2]))) {
            d->p.roughness = F(1);
            d->distribution = (sp__microfacet)dist_of(ins->ip[0]);
        }
        return;
    case SP__OP_ANISOTROPIC:
        if ((d = add_closure(m, SP__CL_GLOSSY, V(0), w, ins->in[4]))) {
            d->p.roughness = F(1);
            d->distribution = (sp__microfacet)dist_of(ins->ip[0]);
            d->anisotropy = F(2);
            sp__v3 T = ins->in[5] == SP__SVM_NONE ? radial_tangent(m, 2) : sp__v3_normalize(V(5));
            float rot = F(3);
            if (rot != 0) { /* Rodrigues about N by 2 pi rotation */
                float a = 2.0f * SP__PI * rot, ca = cosf(a), sa = sinf(a);
                sp__v3 n = d->N;
                T = sp__v3_add(sp__v3_add(sp__v3_scale(T, ca), sp__v3_scale(sp__v3_cross(n, T), sa)),
                               sp__v3_scale(n, sp__v3_dot(n, T) * (1.0f - ca)));
            }
            d->T = T;
        }
        return;
    case SP__OP_GLASS:
    case SP__OP_REFRACTION:
        if ((d = add_closure(m, ins->op == SP__OP_GLASS ? SP__CL_GLASS : SP__CL_REFRACTION, V(0), w,
                             ins->in[3]))) {
            d->p.roughness = F(1);
            d->p.ior = F(2);
            d->distribution = (sp__microfacet)dist_of(ins->ip[0]);
        }
        return;
    case SP__OP_TRANSPARENT:
        add_closure(m, SP__CL_TRANSPARENT, V(0), w, 0);
        return;
    case SP__OP_TRANSLUCENT:
        add_closure(m, SP__CL_TRANSLUCENT, V(0), w, ins->in[1]);
        return;
    case SP__OP_VELVET:
        if ((d = add_closure(m, SP__CL_VELVET, V(0), w, ins->in[2])))
            d->p.roughness = F(1);
        return;
    case SP__OP_EMISSION: {
        sp__v3 e = sp__v3_scale(V(0), F(1) * w);
        if (e.x != 0 || e.y != 0 || e.z != 0)
            res->emission = sp__v3_add(res->emission, e);
        return;
    }
    case SP__OP_HOLDOUT:
        res->holdout += w;
        return;
    default:
        return;
    }
}

/* --- the rest ------------------------------------------------------------------------ */

static void run_point_op(vm *m, const sp__svm_insn *ins)
{
    const sp__svm_ctx *c = m->c;
    int k = m->cur;
    sp__v3 N = v3(m->r + 0);
    switch ((sp__svm_op)ins->op) {
    case SP__OP_MIXW: {
        float f = clamp01(F(0)), w = F(1);
        outf(m, ins, 0, w * (1.0f - f));
        outf(m, ins, 1, w * f);
        return;
    }
    case SP__OP_POINT:
        point_at(m, ins->ip[0]);
        return;
    case SP__OP_SET_N: {
        sp__v3 n = V(0);
        m->r[0] = n.x;
        m->r[1] = n.y;
        m->r[2] = n.z;
        m->n_changed = 1;
        m->res->normal = n;
        return;
    }
    case SP__OP_DISP_HEIGHT:
        outf(m, ins, 0, sp__v3_dot(V(0), V(1)));
        return;
    case SP__OP_TEXCOORD: {
        sp__v3 po = m->Pobj[k];
        outv(m, ins, 0, generated(m, po));
        outv(m, ins, 1, sp__v3_normalize(sp__xform_normal(c->to_world, N))); /* to object space */
        outv(m, ins, 2, sp__v3_make(m->uv[k][0], m->uv[k][1], 0));
        outv(m, ins, 3, po);
        if (ins->out[4] == SP__SVM_NONE && ins->out[5] == SP__SVM_NONE) {
            /* nothing reads the camera-space outputs */
        } else if (c->world_to_camera) {
            sp__v3 q = sp__xform_point(c->world_to_camera, m->P[k]);
            outv(m, ins, 4, sp__v3_make(q.x, q.y, -q.z));
            float z = -q.z;
            float wx = z != 0 ? (float)((c->fx * q.x / z + c->cx) / c->width) : 0.0f;
            float wy = z != 0 ? (float)(1.0 - (c->cy - c->fy * q.y / z) / c->height) : 0.0f;
            outv(m, ins, 5, sp__v3_make(wx, wy, 0));
        } else {
            outv(m, ins, 4, sp__v3_make(0, 0, 0));
            outv(m, ins, 5, sp__v3_make(0, 0, 0));
        }
        outv(m, ins, 6, sp__v3_sub(sp__v3_scale(N, 2.0f * sp__v3_dot(N, c->I)), c->I));
        return;
    }
    case SP__OP_GEOMETRY:
        outv(m, ins, 0, m->P[k]);
        outv(m, ins, 1, N);
        outv(m, ins, 2, radial_tangent(m, 2));
        outv(m, ins, 3, c->Ng);
        outv(m, ins, 4, c->I);
        outv(m, ins, 5, sp__v3_make(1.0f - c->bary[0] - c->bary[1], c->bary[0], 0));
        outf(m, ins, 6, c->backfacing ? 1.0f : 0.0f);
        outf(m, ins, 7, c->pointiness);
        outf(m, ins, 8, c->island_random);
        return;
    case SP__OP_LAYER_WEIGHT: {
        float blend = F(0);
        sp__v3 n = sp__v3_normalize(V(1));
        float eta = sp__fmaxf(1.0f - blend, 1e-5f);
        eta = c->backfacing ? eta : 1.0f / eta;
        float cosi = sp__v3_dot(c->I, n);
        outf(m, ins, 0, sp__fresnel_dielectric(cosi, eta));
        float f = fabsf(cosi);
        if (blend != 0.5f) {
            float b = blend < 0 ? 0 : blend > 1.0f - 1e-5f ? 1.0f - 1e-5f : blend;
            b = b < 0.5f ? 2.0f * b : 0.5f / (1.0f - b);
            f = powf(f, b);
        }
        outf(m, ins, 1, 1.0f - f);
        return;
    }
    case SP__OP_FRESNEL: {
        sp__v3 n = sp__v3_normalize(V(1));
        float eta = sp__fmaxf(F(0), 1e-5f);
        eta = c->backfacing ? 1.0f / eta : eta;
        outf(m, ins, 0, sp__fresnel_dielectric(sp__v3_dot(c->I, n), eta));
        return;
    }
    case SP__OP_LIGHT_PATH: {
        unsigned f = c->path;
        outf(m, ins, 0, (f & SP__PATH_CAMERA) ? 1.0f : 0.0f);
        outf(m, ins, 1, (f & SP__PATH_SHADOW) ? 1.0f : 0.0f);
        outf(m, ins, 2, (f & SP__PATH_DIFFUSE) ? 1.0f : 0.0f);
        outf(m, ins, 3, (f & SP__PATH_GLOSSY) ? 1.0f : 0.0f);
        outf(m, ins, 4, (f & SP__PATH_SINGULAR) ? 1.0f : 0.0f);
        outf(m, ins, 5, (f & SP__PATH_REFLECT) ? 1.0f : 0.0f);
        outf(m, ins, 6, (f & SP__PATH_TRANSMIT) ? 1.0f : 0.0f);
        outf(m, ins, 7, c->ray_length);
        outf(m, ins, 8, (float)c->ray_depth);
        outf(m, ins, 9, (float)c->diffuse_depth);
        outf(m, ins, 10, (float)c->glossy_depth);
        outf(m, ins, 11, (float)c->transparent_depth);
        outf(m, ins, 12, (float)c->transmission_depth);
        return;
    }
    case SP__OP_ATTRIBUTE: {
        if (ins->ip[0] == 1) { /* the colour attribute: Fac is the mean of RGB */
            sp__v3 col = sp__v3_make(c->color[0], c->color[1], c->color[2]);
            float a = c->has_color ? c->color[3] : 1.0f; /* missing: (0, 0, 0), alpha 1 */
            outc(m, ins, 0, col, a);
            outv(m, ins, 1, col);
            outf(m, ins, 2, (col.x + col.y + col.z) / 3.0f);
            outf(m, ins, 3, a);
            return;
        }
        sp__v3 uv = sp__v3_make(m->uv[k][0], m->uv[k][1], 0);
        outc(m, ins, 0, uv, 1);
        outv(m, ins, 1, uv);
        outf(m, ins, 2, uv.x); /* a float2 attribute's Fac is its first component */
        outf(m, ins, 3, 1.0f);
        return;
    }
    case SP__OP_TANGENT:
        outv(m, ins, 0, ins->ip[0] ? uv_tangent(m, N) : radial_tangent(m, ins->ip[1]));
        return;
    case SP__OP_UVMAP:
        outv(m, ins, 0, sp__v3_make(m->uv[k][0], m->uv[k][1], 0));
        return;
    case SP__OP_OBJECT_INFO:
        outv(m, ins, 0, c->object_location);
        outc(m, ins, 1, sp__v3_make(1, 1, 1), 1);
        outf(m, ins, 2, 1.0f);
        outf(m, ins, 3, c->object_index);
        outf(m, ins, 4, c->material_index);
        outf(m, ins, 5, c->object_random);
        return;
    case SP__OP_TEX_IMAGE: {
        sp__v3 co = V(0);
        float t[4];
        const sp__texture *img = c->images ? c->images[ins->data] : NULL;
        int interp = ins->ip[0], ext = ins->ip[1];
        switch (ins->ip[2]) {
        case 1: /* BOX: three planar lookups blended by the object-space normal */
            image_box(img, interp, ext, co, sp__xform_normal(c->to_world, N), ins->fp[0], t);
            break;
        case 2: /* SPHERE */
        case 3: { /* TUBE */
            sp__v3 d = sp__v3_make(2.0f * (co.x - 0.5f), 2.0f * (co.y - 0.5f), 2.0f * (co.z - 0.5f));
            float u = 0, v = 0;
            if (ins->ip[2] == 3) {
                float len = sqrtf(d.x * d.x + d.y * d.y);
                if (len > 0) {
                    u = (1.0f - atan2f(d.x / len, d.y / len) / SP__PI) * 0.5f;
                    v = (d.z + 1.0f) * 0.5f;
                }
            } else {
                float len = sp__v3_length(d);
                if (len > 0) {
                    u = d.x == 0 && d.y == 0 ? 0.0f : (1.0f - atan2f(d.x, d.y) / SP__PI) * 0.5f;
                    float z = d.z / len;
                    v = 1.0f - (z >= 1.0f ? 0.0f : z <= -1.0f ? SP__PI : acosf(z)) / SP__PI;
                }
            }
            sp__texture_sample(img, u, v, interp, ext, t);
            break;
        }
        default:
            sp__texture_sample(img, co.x, co.y, interp, ext, t);
            break;
        }
        outc(m, ins, 0, v3(t), t[3]);
        outf(m, ins, 1, t[3]);
        return;
    }
    case SP__OP_BUMP: {
        /* 0 Strength 1 Distance 2 Height (centre) 3 Normal; 4, 5 heights at
         * P + dPdx, P + dPdy */
        sp__v3 nin = sp__v3_normalize(V(3));
        sp__v3 dPdx = sp__v3_sub(m->P[1], m->P[0]), dPdy = sp__v3_sub(m->P[2], m->P[0]);
        float hc = F(2), dhdx = F(4) - hc, dhdy = F(5) - hc;
        sp__v3 Rx = sp__v3_cross(dPdy, nin), Ry = sp__v3_cross(nin, dPdx);
        float det = sp__v3_dot(dPdx, Rx);
        sp__v3 grad = sp__v3_add(sp__v3_scale(Rx, dhdx), sp__v3_scale(Ry, dhdy));
        float strength = sp__fmaxf(F(0), 0.0f), dist = F(1);
        if (ins->ip[0])
            dist = -dist;
        float sgn = det < 0 ? -1.0f : det > 0 ? 1.0f : 0.0f;
        sp__v3 n = sp__v3_normalize(sp__v3_sub(sp__v3_scale(nin, fabsf(det)),
                                               sp__v3_scale(grad, dist * sgn)));
        if (sp__v3_length(n) > 0.5f)
            n = sp__v3_normalize(sp__v3_add(sp__v3_scale(n, strength),
                                            sp__v3_scale(nin, 1.0f - strength)));
        else
            n = nin;
        outv(m, ins, 0, valid_reflection(c->Ng, c->I, n));
        return;
    }
    case SP__OP_NORMAL_MAP: {
        /* 0 Strength 1 Color; as Cycles' svm_node_normal_map: the map's
         * normal on the outward side, turned to the viewer's side for a
         * back face, mixed with N by Strength (when it is not 1) */
        sp__v3 col = V(1);
        sp__v3 tn = sp__v3_make(2 * (col.x - 0.5f), 2 * (col.y - 0.5f), 2 * (col.z - 0.5f));
        sp__v3 nm;
        switch (ins->ip[0]) {
        case 0: {
            /* in object space, with the interpolated (not normalised)
             * MikkTSpace tangent and vertex normal; without tangents (no UV
             * map) Cycles gives 0, then N */
            nm = sp__svm_tangent_space_normal(c->tangent_obj, c->tangent_sign, c->normal_obj,
                                              c->to_object, tn);
            break;
        }
        case 1: case 3: /* object (Blender's convention: y and z negated) */
            if (ins->ip[0] == 3)
                tn = sp__v3_make(tn.x, -tn.y, -tn.z);
            nm = sp__v3_normalize(sp__xform_normal(c->to_object, tn));
            break;
        default: /* world */
            if (ins->ip[0] == 4)
                tn = sp__v3_make(tn.x, -tn.y, -tn.z);
            nm = sp__v3_normalize(tn);
            break;
        }
        if (c->backfacing)
            nm = sp__v3_neg(nm);
        float strength = F(0);
        if (strength != 1.0f) {
            strength = sp__fmaxf(strength, 0.0f);
            nm = sp__v3_normalize(sp__v3_add(N, sp__v3_scale(sp__v3_sub(nm, N), strength)));
        }
        if (nm.x == 0 && nm.y == 0 && nm.z == 0)
            nm = N;
        outv(m, ins, 0, nm); /* no ensure_valid_reflection here (Cycles 3.4) */
        return;
    }
    case SP__OP_VECTOR_TRANSFORM: {
        /* vector_type POINT VECTOR NORMAL; spaces WORLD OBJECT CAMERA.  As
         * Cycles: Vector and Normal both transform as directions (the normal
         * is normalised after, not transformed by the inverse transpose);
         * camera space is Cycles' (x right, y up, z forward: Blender's camera
         * space with z negated). */
        sp__v3 v = V(0);
        int dir = ins->ip[0] != 0, from = ins->ip[1], to = ins->ip[2];
        if (from != to) {
            if (from == 1)
                v = dir ? sp__xform_vector(c->to_world, v) : sp__xform_point(c->to_world, v);
            else if (from == 2) {
                sp__xform cam_to_world;
                if (c->world_to_camera && sp__xform_inverse(c->world_to_camera, &cam_to_world)) {
                    v.z = -v.z;
                    v = dir ? sp__xform_vector(&cam_to_world, v) : sp__xform_point(&cam_to_world, v);
                }
            }
            if (to == 1)
                v = dir ? sp__xform_vector(c->to_object, v) : sp__xform_point(c->to_object, v);
            else if (to == 2 && c->world_to_camera) {
                v = dir ? sp__xform_vector(c->world_to_camera, v)
                        : sp__xform_point(c->world_to_camera, v);
                v.z = -v.z;
            }
        }
        if (ins->ip[0] == 2)
            v = sp__v3_normalize(v);
        outv(m, ins, 0, v);
        return;
    }
    default:
        return;
    }
}

void sp__svm_eval(const sp__program *p, const sp__svm_ctx *ctx, sp__svm_result *out)
{
    float r[SP__SVM_MAX_REGS];
    vm m;
    m.r = r;
    m.k = ctx->constants ? ctx->constants : p->constants;
    m.p = p;
    m.c = ctx;
    m.have[0] = 1;
    m.have[1] = m.have[2] = 0;
    m.P[0] = ctx->P;
    m.Pobj[0] = sp__xform_point(ctx->to_object, ctx->P);
    m.uv[0][0] = ctx->uv[0];
    m.uv[0][1] = ctx->uv[1];
    m.cur = 0;
    m.n_changed = 0;
    m.res = out;
    out->closure_count = 0;
    out->closures_dropped = 0;
    out->emission = sp__v3_make(0, 0, 0);
    out->holdout = 0;
    out->normal = ctx->N;
    r[0] = ctx->N.x;
    r[1] = ctx->N.y;
    r[2] = ctx->N.z;
    for (size_t i = 0; i < p->code_count; i++) {
        const sp__svm_insn *ins = &p->code[i];
        if (ins->op >= SP__OP_PRINCIPLED && ins->op <= SP__OP_HOLDOUT)
            run_closure(&m, ins);
        else if (!run_pure_op(&m, ins))
            run_point_op(&m, ins);
    }
}

float sp__svm_object_random(const char *name)
{
    uint32_t h = 0;
    for (const unsigned char *s = (const unsigned char *)name; s && *s; s++)
        h = h * 37u + *s;
    return sp__hash_uint2_to_float(h, 0);
}

void sp__svm_ctx_for_hit(const sp__svm_hit *h, sp__v3 wo, const sp__svm_camera *cam,
                         const sp__svm_path *path, const float *constants,
                         const sp__texture *const *images, sp__svm_ctx *c)
{
    memset(c, 0, sizeof *c);
    int back = sp__v3_dot(h->ng, wo) < 0;
    c->P = h->p;
    c->N = back ? sp__v3_neg(h->ns) : h->ns;
    c->Ng = back ? sp__v3_neg(h->ng) : h->ng;
    c->I = wo;
    c->backfacing = back;
    c->dpdu = h->dpdu;
    c->dpdv = h->dpdv;
    c->uv[0] = h->uv[0];
    c->uv[1] = h->uv[1];
    memcpy(c->color, h->color, sizeof c->color);
    c->has_color = h->has_color;
    c->tangent_obj = h->tangent_obj;
    c->normal_obj = h->normal_obj;
    c->tangent_sign = h->tangent_sign;
    c->bary[0] = h->bary[0];
    c->bary[1] = h->bary[1];
    c->pointiness = h->pointiness;
    c->island_random = h->island_random;
    c->to_world = h->to_world;
    c->to_object = h->to_object;
    c->bbox_min = sp__v3_make(h->bbox_min[0], h->bbox_min[1], h->bbox_min[2]);
    c->bbox_max = sp__v3_make(h->bbox_max[0], h->bbox_max[1], h->bbox_max[2]);
    c->object_location = sp__v3_make(h->to_world->m[3], h->to_world->m[7], h->to_world->m[11]);
    c->object_random = h->object_random;
    c->object_index = 0;
    c->material_index = 0;
    c->world_to_camera = cam->world_to_camera;
    c->fx = cam->fx;
    c->fy = cam->fy;
    c->cx = cam->cx;
    c->cy = cam->cy;
    c->width = cam->width;
    c->height = cam->height;
    c->path = path->flags;
    c->ray_length = path->length;
    c->ray_depth = path->depth;
    c->diffuse_depth = path->diffuse;
    c->glossy_depth = path->glossy;
    c->transmission_depth = path->transmission;
    c->transparent_depth = path->transparent;
    float fp = path->spread * path->distance;
    c->bump_step = fp > 0 && isfinite(fp)
                       ? fp
                       : 1e-3f * sp__fmaxf(1.0f, sp__fmaxf(fabsf(h->p.x),
                                                           sp__fmaxf(fabsf(h->p.y), fabsf(h->p.z))));
    c->constants = constants;
    c->images = images;
}

float sp__svm_camera_spread(const sp__svm_camera *cam, sp__v3 dir)
{
    if (!cam->world_to_camera || !(cam->fx > 0) || !(cam->fy > 0))
        return 0;
    sp__v3 q = sp__xform_vector(cam->world_to_camera, dir);
    if (!(q.z < 0))
        return 0;
    /* on the plane one unit in front: one pixel is 1/fx by 1/fy */
    sp__v3 D = sp__v3_make(q.x / -q.z, q.y / -q.z, 1.0f);
    sp__v3 n = sp__v3_normalize(D);
    sp__v3 nx = sp__v3_normalize(sp__v3_make(D.x + (float)(1.0 / cam->fx), D.y, 1.0f));
    sp__v3 ny = sp__v3_normalize(sp__v3_make(D.x, D.y + (float)(1.0 / cam->fy), 1.0f));
    return 0.5f * (sp__v3_length(sp__v3_sub(nx, n)) + sp__v3_length(sp__v3_sub(ny, n)));
}

sp__v3 sp__svm_tangent_space_normal(sp__v3 T, float sign, sp__v3 n0, const sp__xform *to_object,
                                    sp__v3 tn)
{
    if (T.x == 0 && T.y == 0 && T.z == 0)
        return T;
    sp__v3 B = sp__v3_scale(sp__v3_cross(n0, T), sign);
    sp__v3 nm = sp__v3_normalize(sp__v3_add(sp__v3_add(sp__v3_scale(T, tn.x), sp__v3_scale(B, tn.y)),
                                            sp__v3_scale(n0, tn.z)));
    return sp__v3_normalize(sp__xform_normal(to_object, nm));
}
