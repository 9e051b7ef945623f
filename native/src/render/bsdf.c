/*
 * bsdf.c - Blender 3.4 Cycles' Principled BSDF (v1) subset; see bsdf.h and
 * docs/bsdf.md.
 *
 * Cycles functions followed (intern/cycles/kernel/...):
 *   svm/closure.h           svm_node_closure_bsdf, CLOSURE_BSDF_PRINCIPLED_ID:
 *                           lobe weights, specular IOR, cspec0, glass split
 *   closure/bsdf_principled_diffuse.h
 *                           bsdf_principled_diffuse_compute_brdf (FULL)
 *   closure/bsdf_microfacet.h
 *                           microfacet_ggx_D, microfacet_ggx_lambda,
 *                           microfacet_ggx_sample_vndf,
 *                           bsdf_microfacet_ggx_eval_reflect/_transmit,
 *                           bsdf_microfacet_ggx_sample, reflection_color,
 *                           bsdf_microfacet_fresnel_color
 *   closure/bsdf_util.h     fresnel_dielectric_cos, fresnel_dielectric,
 *                           interpolate_fresnel_color, schlick_fresnel
 *   sample/mapping.h        concentric_sample_disk, sample_cos_hemisphere
 *
 * Everything below works in the "viewer side" frame: the shading frame,
 * mirrored in z when wo.z < 0, so that wo.z > 0 always.
 */
#include "render/bsdf.h"
#include "render/shader/microfacet_multi.h"

#include <float.h>
#include <math.h>
#include <stddef.h>

#define EPS_COS 1e-7f
#define WEIGHT_CUTOFF 1e-6f /* Cycles CLOSURE_WEIGHT_CUTOFF */

static inline float clamp01(float x)
{
    /* fmaxf/fminf return the other operand for NaN: NaN -> 0. */
    return sp__fminf(sp__fmaxf(x, 0.0f), 1.0f);
}
static inline float average3(sp__v3 c) { return (c.x + c.y + c.z) * (1.0f / 3.0f); }
static inline sp__v3 splat(float v) { return sp__v3_make(v, v, v); }
static inline sp__v3 saturate3(sp__v3 c) { return sp__v3_make(clamp01(c.x), clamp01(c.y), clamp01(c.z)); }
static inline float finite_or0(float x) { return isfinite(x) ? x : 0.0f; }

/* ------------------------------------------------------------------ */
/* Building blocks                                                    */

float sp__fresnel_dielectric(float cos_i, float eta)
{
    /* Cycles fresnel_dielectric_cos */
    float c = fabsf(cos_i);
    float g = eta * eta - 1.0f + c * c;
    if (g > 0.0f) {
        g = sqrtf(g);
        float A = (g - c) / (g + c);
        float B = (c * (g + c) - 1.0f) / (c * (g - c) + 1.0f);
        return 0.5f * A * A * (1.0f + B * B);
    }
    return 1.0f; /* total internal reflection */
}

/* (1 - u)^5 clamped: Cycles schlick_fresnel. */
static inline float schlick_weight(float u)
{
    float m = clamp01(1.0f - u);
    float m2 = m * m;
    return m2 * m2 * m;
}

float sp__ggx_D(sp__v3 m, float a2)
{
    if (!(m.z > 0.0f))
        return 0.0f;
    /* alpha^2 / (pi (cos^2 (alpha^2 + tan^2))^2), with
     * cos^2 (alpha^2 + tan^2) = alpha^2 cos^2 + sin^2 written with the
     * components so that it stays accurate near m = n for tiny alpha. */
    float d = a2 * m.z * m.z + (m.x * m.x + m.y * m.y);
    return a2 / (SP__PI * d * d);
}

float sp__ggx_lambda(sp__v3 w, float a2)
{
    /* 0.5 (sqrt(1 + alpha^2 tan^2) - 1), cancellation-free */
    float z2 = w.z * w.z;
    if (!(z2 > 0.0f))
        return FLT_MAX;
    float x = a2 * (w.x * w.x + w.y * w.y) / z2;
    return 0.5f * x / (sqrtf(1.0f + x) + 1.0f);
}

/* Shirley-Chiu concentric map of [0,1)^2 onto the unit disk (Cycles
 * concentric_sample_disk). */
static void concentric_disk(float u1, float u2, float *x, float *y)
{
    float a = 2.0f * u1 - 1.0f, b = 2.0f * u2 - 1.0f, r, phi;
    if (a == 0.0f && b == 0.0f) {
        *x = *y = 0.0f;
        return;
    }
    if (a * a > b * b) {
        r = a;
        phi = (SP__PI * 0.25f) * (b / a);
    } else {
        r = b;
        phi = SP__PI * 0.5f - (SP__PI * 0.25f) * (a / b);
    }
    *x = r * cosf(phi);
    *y = r * sinf(phi);
}

/* Heitz 2018, "Sampling the GGX Distribution of Visible Normals" (Cycles
 * microfacet_ggx_sample_vndf), isotropic.  v.z > 0. */
static sp__v3 ggx_sample_vndf(sp__v3 v, float alpha, float u1, float u2)
{
    sp__v3 vh = sp__v3_normalize(sp__v3_make(alpha * v.x, alpha * v.y, v.z));
    float lensq = vh.x * vh.x + vh.y * vh.y;
    sp__v3 t1 = lensq > 1e-7f ? sp__v3_scale(sp__v3_make(-vh.y, vh.x, 0.0f), 1.0f / sqrtf(lensq))
                              : sp__v3_make(1.0f, 0.0f, 0.0f);
    sp__v3 t2 = sp__v3_cross(vh, t1);
    float tx, ty;
    concentric_disk(u1, u2, &tx, &ty);
    float s = 0.5f * (1.0f + vh.z);
    ty = (1.0f - s) * sqrtf(sp__fmaxf(0.0f, 1.0f - tx * tx)) + s * ty;
    float tz = sqrtf(sp__fmaxf(0.0f, 1.0f - tx * tx - ty * ty));
    sp__v3 mh = sp__v3_add(sp__v3_add(sp__v3_scale(t1, tx), sp__v3_scale(t2, ty)),
                           sp__v3_scale(vh, tz));
    return sp__v3_normalize(sp__v3_make(alpha * mh.x, alpha * mh.y, sp__fmaxf(0.0f, mh.z)));
}

/* ------------------------------------------------------------------ */
/* Initialisation                                                     */

void sp__bsdf_init(sp__bsdf *b, const sp__bsdf_params *p)
{
    b->bump = 0;
    b->multi = 0;
    b->seed = 0;
    b->ng = sp__v3_make(0.0f, 0.0f, 1.0f);
    sp__v3 base = sp__v3_make(sp__fmaxf(p->base_color.x, 0.0f), sp__fmaxf(p->base_color.y, 0.0f),
                              sp__fmaxf(p->base_color.z, 0.0f));
    float metallic = clamp01(p->metallic);
    float transmission = clamp01(p->transmission);
    float roughness = clamp01(p->roughness);
    float specular = sp__fminf(sp__fmaxf(p->specular, 0.0f), 10.0f);
    float ior = p->ior;
    if (!(ior > 1e-5f))
        ior = 1e-5f; /* Cycles: fmaxf(ior, 1e-5f) */
    if (!(ior < 1e6f))
        ior = 1e6f;

    /* svm_node_closure_bsdf, CLOSURE_BSDF_PRINCIPLED_ID */
    float diffuse_w = (1.0f - metallic) * (1.0f - transmission);
    float final_transmission = transmission * (1.0f - metallic);
    float specular_w = 1.0f - final_transmission;

    b->lobes = 0;
    b->delta = 0;
    b->diffuse_weight = sp__v3_scale(base, diffuse_w);
    b->diffuse_roughness = roughness;
    b->specular_weight = specular_w;
    /* specular tint 0: tmp_col = 1 */
    b->cspec0 = saturate3(sp__v3_add(splat(0.08f * specular * (1.0f - metallic)),
                                     sp__v3_scale(base, metallic)));
    b->specular_eta = 2.0f / (1.0f - sqrtf(0.08f * specular)) - 1.0f;
    b->specular_f0 = sp__fresnel_dielectric(1.0f, b->specular_eta);
    b->glass_weight = final_transmission;
    b->glass_color = base;
    b->ior = ior;
    float alpha = clamp01(roughness * roughness);
    b->alpha = alpha;

    if (diffuse_w > WEIGHT_CUTOFF && average3(b->diffuse_weight) >= WEIGHT_CUTOFF)
        b->lobes |= 1u << SP__LOBE_DIFFUSE;
    if (specular_w > WEIGHT_CUTOFF && (specular > WEIGHT_CUTOFF || metallic > WEIGHT_CUTOFF))
        b->lobes |= 1u << SP__LOBE_SPECULAR;
    if (final_transmission > WEIGHT_CUTOFF)
        b->lobes |= (1u << SP__LOBE_GLASS_REFLECT) | (1u << SP__LOBE_GLASS_REFRACT);
    if (alpha * alpha <= SP__BSDF_DELTA_ALPHA2)
        b->delta |= (1u << SP__LOBE_SPECULAR) | (1u << SP__LOBE_GLASS_REFLECT) |
                    (1u << SP__LOBE_GLASS_REFRACT);
    b->delta &= b->lobes;
}

void sp__bsdf_set_multiscatter(sp__bsdf *b, uint32_t seed)
{
    b->seed = seed;
    b->multi = 0;
    float r = b->diffuse_roughness; /* the roughness */
    if ((b->lobes & (1u << SP__LOBE_SPECULAR)) && r > 0.075f)
        b->multi |= 1u << SP__LOBE_SPECULAR;
    if ((b->lobes & (1u << SP__LOBE_GLASS_REFLECT)) && r > 5e-2f)
        b->multi |= (1u << SP__LOBE_GLASS_REFLECT) | (1u << SP__LOBE_GLASS_REFRACT);
    b->delta &= ~b->multi;
}

void sp__bsdf_blur(sp__bsdf *b, float alpha_min)
{
    if (!(alpha_min > b->alpha))
        return;
    b->alpha = clamp01(alpha_min);
    if (b->alpha * b->alpha > SP__BSDF_DELTA_ALPHA2)
        b->delta = 0; /* only microfacet lobes are ever delta */
}

int sp__bsdf_is_delta(const sp__bsdf *b)
{
    unsigned nondelta = b->lobes & ~b->delta;
    /* Index-matched glass: the refraction is a delta lobe (straight
     * through) and the reflection has F = 0. */
    if (fabsf(b->ior - 1.0f) < 1e-4f)
        nondelta &= ~((1u << SP__LOBE_GLASS_REFRACT) | (1u << SP__LOBE_GLASS_REFLECT));
    return b->lobes != 0 && nondelta == 0;
}

/* ------------------------------------------------------------------ */
/* The state that depends on wo                                       */

typedef struct side {
    sp__v3 wo;         /* viewer-side frame: wo.z > 0 */
    float flip;        /* +1, or -1 when the frame is mirrored */
    float eta;         /* glass eta seen from wo's side */
    float glass_F;     /* F(N.wo, eta) */
    unsigned lobes;    /* lobes with a non-zero weight from this side */
    unsigned delta;    /* delta lobes among them */
    sp__v3 w[SP__LOBE_COUNT];   /* closure weights (Cycles sc->weight) */
    float sw[SP__LOBE_COUNT];   /* Cycles' sample weights */
    float p[SP__LOBE_COUNT];    /* lobe selection probabilities */
} side;

/* Cycles interpolate_fresnel_color for the specular lobe. */
static sp__v3 specular_fresnel(const sp__bsdf *b, float cos_lh)
{
    float F0 = b->specular_f0;
    float FH = (sp__fresnel_dielectric(cos_lh, b->specular_eta) - F0) / (1.0f - F0);
    /* F(cos) >= F(1) = F0 for eta >= 1; the clamp only removes float
     * rounding (a black metal must not reflect -1e-8) */
    FH = clamp01(FH);
    return sp__v3_add(sp__v3_scale(b->cspec0, 1.0f - FH), splat(FH));
}

/* 0 when wo is unusable (at the horizon, not finite). */
static int side_setup(const sp__bsdf *b, sp__v3 wo, side *s)
{
    s->lobes = 0;
    if (!(fabsf(wo.z) >= EPS_COS) || !isfinite(wo.x) || !isfinite(wo.y) || !isfinite(wo.z))
        return 0;
    s->flip = wo.z < 0.0f ? -1.0f : 1.0f;
    s->wo = sp__v3_make(wo.x, wo.y, fabsf(wo.z));
    s->eta = s->flip > 0.0f ? b->ior : 1.0f / b->ior;
    /* only the glass lobes use it */
    s->glass_F = (b->lobes & (1u << SP__LOBE_GLASS_REFLECT))
                     ? sp__fresnel_dielectric(s->wo.z, s->eta)
                     : 0.0f;
    s->delta = b->delta;
    if (fabsf(s->eta - 1.0f) < 1e-4f) /* Cycles: index matched refraction is singular */
        s->delta |= 1u << SP__LOBE_GLASS_REFRACT;

    for (int k = 0; k < SP__LOBE_COUNT; k++) {
        s->w[k] = splat(0.0f);
        s->sw[k] = 0.0f;
        s->p[k] = 0.0f;
    }
    float floor_w[SP__LOBE_COUNT] = {0};
    if (b->lobes & (1u << SP__LOBE_DIFFUSE)) {
        s->w[SP__LOBE_DIFFUSE] = b->diffuse_weight;
        s->sw[SP__LOBE_DIFFUSE] = fabsf(average3(b->diffuse_weight));
    }
    if (b->lobes & (1u << SP__LOBE_SPECULAR)) {
        s->w[SP__LOBE_SPECULAR] = splat(b->specular_weight);
        /* bsdf_microfacet_fresnel_color: sample weight *= average(F(N.wo)) */
        s->sw[SP__LOBE_SPECULAR] =
            b->specular_weight * fabsf(average3(specular_fresnel(b, s->wo.z)));
        floor_w[SP__LOBE_SPECULAR] = b->specular_weight;
    }
    if (b->lobes & (1u << SP__LOBE_GLASS_REFLECT)) {
        float w = b->glass_weight * s->glass_F;
        s->w[SP__LOBE_GLASS_REFLECT] = splat(w);
        s->sw[SP__LOBE_GLASS_REFLECT] = w; /* white Fresnel color */
        /* refraction weight: fmaxf(0.0001f, 1 - fresnel), "to prevent MNEE
         * from receiving a null BSDF" */
        sp__v3 wt = sp__v3_scale(b->glass_color, b->glass_weight * sp__fmaxf(1e-4f, 1.0f - s->glass_F));
        s->w[SP__LOBE_GLASS_REFRACT] = wt;
        s->sw[SP__LOBE_GLASS_REFRACT] = fabsf(average3(wt));
        if (b->multi & (1u << SP__LOBE_GLASS_REFLECT)) {
            /* Multiscatter GGX glass: one closure (reflection and
             * refraction by the walk), weight and sample weight the glass
             * weight (its white cspec0 makes Cycles' Fresnel adjustment 1) */
            s->w[SP__LOBE_GLASS_REFLECT] = splat(b->glass_weight);
            s->sw[SP__LOBE_GLASS_REFLECT] = b->glass_weight;
            s->w[SP__LOBE_GLASS_REFRACT] = splat(0.0f);
            s->sw[SP__LOBE_GLASS_REFRACT] = 0.0f;
        }
    }
    float sum = 0.0f;
    for (int k = 0; k < SP__LOBE_COUNT; k++) {
        /* A lobe whose Fresnel factor vanishes at N.wo (black metal seen
         * head-on) would never be sampled although it reflects at other
         * microfacets: keep a small share, which changes noise, not the
         * expected value. */
        float sw = sp__fmaxf(s->sw[k], 1e-3f * floor_w[k]);
        if (!(sw >= WEIGHT_CUTOFF) || !(sp__v3_max_component(s->w[k]) > 0.0f))
            sw = 0.0f;
        else
            s->lobes |= 1u << k;
        s->p[k] = sw;
        sum += sw;
    }
    if (!(sum > 0.0f)) {
        s->lobes = 0;
        return 1;
    }
    for (int k = 0; k < SP__LOBE_COUNT; k++)
        s->p[k] /= sum;
    s->delta &= s->lobes;
    return 1;
}

/* ------------------------------------------------------------------ */
/* Lobes, viewer-side frame (wo.z >= EPS_COS)                         */

/* bsdf_principled_diffuse_compute_brdf / NdotL, components FULL; wi.z > 0. */
static float diffuse_f(float roughness, sp__v3 wo, sp__v3 wi)
{
    float FV = schlick_weight(wo.z), FL = schlick_weight(wi.z);
    float f = (1.0f - 0.5f * FV) * (1.0f - 0.5f * FL);
    /* retro-reflection: LH2 = 2 (L.H)^2 = L.V + 1 */
    float RR = roughness * (sp__v3_dot(wi, wo) + 1.0f);
    f += RR * (FL + FV + FL * FV * (RR - 1.0f));
    return f * SP__INV_PI;
}

/* GGX reflection through the microfacet m (the half vector): D G / (4 cos
 * cos) without the Fresnel factor, and the VNDF pdf D G1(wo) / (4 wo.z). */
static float ggx_reflect_m(float a2, sp__v3 wo, sp__v3 wi, sp__v3 m, float *pdf)
{
    float D = sp__ggx_D(m, a2);
    float lo = sp__ggx_lambda(wo, a2), li = sp__ggx_lambda(wi, a2);
    float common = D * 0.25f / wo.z;
    *pdf = finite_or0(common / (1.0f + lo));
    return finite_or0(common / ((1.0f + lo + li) * wi.z));
}

/* GGX refraction through m (m.z > 0, wo.m > 0, wi.m < 0), eta = eta_wi /
 * eta_wo: f (no cos) and the VNDF pdf mapped through the refraction. */
static float ggx_refract_m(float a2, float eta, sp__v3 wo, sp__v3 wi, sp__v3 m, float *pdf)
{
    float cos_ho = sp__v3_dot(m, wo), cos_hi = sp__v3_dot(m, wi);
    float ht = eta * cos_hi + cos_ho;
    float ht2 = ht * ht;
    float D = sp__ggx_D(m, a2);
    float lo = sp__ggx_lambda(wo, a2), li = sp__ggx_lambda(wi, a2);
    /* eq. 38 of Walter et al. 2007 with the VNDF: see
     * bsdf_microfacet_ggx_eval_transmit */
    float common = fabsf(cos_hi * cos_ho) * D * (eta * eta) / (wo.z * ht2);
    *pdf = finite_or0(common / (1.0f + lo));
    return finite_or0(common / ((1.0f + lo + li) * fabsf(wi.z)));
}

/* The refraction half vector of (wo, wi), oriented to +z; 0 when the pair
 * cannot come from a refraction (Walter's chi+ conditions). */
static int refraction_half(float eta, sp__v3 wo, sp__v3 wi, sp__v3 *m)
{
    sp__v3 ht = sp__v3_neg(sp__v3_add(sp__v3_scale(wi, eta), wo));
    float l2 = sp__v3_dot(ht, ht);
    if (!(l2 > 1e-12f))
        return 0;
    sp__v3 h = sp__v3_scale(ht, 1.0f / sqrtf(l2));
    if (h.z < 0.0f)
        h = sp__v3_neg(h);
    if (!(sp__v3_dot(h, wo) > 0.0f) || !(sp__v3_dot(h, wi) < 0.0f))
        return 0;
    *m = h;
    return 1;
}

void sp__bsdf_set_geometric_normal(sp__bsdf *b, sp__v3 ng_local)
{
    b->bump = 1;
    b->ng = ng_local;
}

/* Cycles' bump_shadowing_term for the diffuse lobe; wi in the viewer-side
 * frame (flip: the side's mirroring of z). */
static float bump_term(const sp__bsdf *b, float flip, sp__v3 wi)
{
    if (!b->bump)
        return 1.0f;
    sp__v3 ng = sp__v3_make(b->ng.x, b->ng.y, b->ng.z * flip);
    float den = wi.z * ng.z;
    if (!(fabsf(den) > 0.0f))
        return 1.0f;
    float g = sp__v3_dot(ng, wi) / den;
    if (g >= 1.0f)
        return 1.0f;
    if (g < 0.0f)
        return 0.0f;
    float g2 = g * g;
    return -g2 * g + g2 + g;
}

/* Multiscatter GGX lobe k (SPECULAR, or GLASS_REFLECT for the whole glass):
 * the walks' settings. */
static float multi_alpha(const sp__bsdf *b) { return sp__mf_clamp_alpha(b->alpha); }

static sp__mf_fresnel multi_fresnel(const sp__bsdf *b, const side *s, int k)
{
    sp__mf_fresnel fr;
    if (k == SP__LOBE_SPECULAR) {
        fr.eta = b->specular_eta;
        fr.F0 = b->specular_f0;
        fr.cspec0 = b->cspec0;
    } else {
        fr.eta = s->eta;
        fr.F0 = sp__fresnel_dielectric(1.0f, s->eta);
        fr.cspec0 = splat(1.0f); /* specular tint 0 */
    }
    return fr;
}

/* f (no cosine) and pdf of Multiscatter lobe k, viewer-side frame. */
static sp__v3 multi_eval(const sp__bsdf *b, const side *s, int k, sp__v3 wi, float *pdf)
{
    *pdf = 0.0f;
    if (k == SP__LOBE_SPECULAR ? !(wi.z >= EPS_COS) : !(fabsf(wi.z) >= EPS_COS))
        return splat(0.0f);
    sp__mf_rng r = {sp__mf_seed(b->seed, (uint32_t)k,
                                sp__mf_float_bits(wi.x) ^ (sp__mf_float_bits(wi.y) * 0x9e3779b1u),
                                sp__mf_float_bits(wi.z) ^ (sp__mf_float_bits(s->wo.z) * 0x85ebca77u))};
    float a = multi_alpha(b);
    sp__mf_fresnel fr = multi_fresnel(b, s, k);
    sp__v3 base = saturate3(b->glass_color), fc;
    float p;
    if (k == SP__LOBE_SPECULAR) {
        p = sp__mf_glossy_pdf(s->wo, wi, a, a);
        if (!(p > 0.0f))
            return splat(0.0f);
        fc = sp__mf_glossy_eval(s->wo, wi, a, a, base, &fr, &r);
    } else {
        p = sp__mf_glass_pdf(s->wo, wi, a, s->eta);
        if (!(p > 0.0f) || !isfinite(p))
            return splat(0.0f);
        fc = sp__mf_glass_eval(s->wo, wi, a, s->eta, base, &fr, &r);
    }
    *pdf = p;
    return sp__v3_scale(sp__v3_mul(s->w[k], fc), 1.0f / fabsf(wi.z));
}

/* Sum over the non-delta lobes in `mask` (viewer-side frame). */
static sp__v3 eval_lobes(const sp__bsdf *b, const side *s, unsigned mask, sp__v3 wi, float *pdf)
{
    sp__v3 f = splat(0.0f);
    float p = 0.0f;
    unsigned use = mask & s->lobes & ~s->delta;
    unsigned mu = use & b->multi;
    use &= ~b->multi;
    const sp__v3 wo = s->wo;
    for (int k = SP__LOBE_SPECULAR; mu && k <= SP__LOBE_GLASS_REFLECT; k++) {
        if (!(mu & (1u << k)))
            continue;
        float pm;
        f = sp__v3_add(f, multi_eval(b, s, k, wi, &pm));
        p += s->p[k] * pm;
    }
    if (wi.z >= EPS_COS) {
        if (use & (1u << SP__LOBE_DIFFUSE)) {
            float fd = diffuse_f(b->diffuse_roughness, wo, wi) * bump_term(b, s->flip, wi);
            f = sp__v3_add(f, sp__v3_scale(s->w[SP__LOBE_DIFFUSE], fd));
            p += s->p[SP__LOBE_DIFFUSE] * wi.z * SP__INV_PI;
        }
        if (use & ((1u << SP__LOBE_SPECULAR) | (1u << SP__LOBE_GLASS_REFLECT))) {
            sp__v3 h = sp__v3_add(wo, wi);
            float l2 = sp__v3_dot(h, h);
            if (l2 > 1e-12f) {
                h = sp__v3_scale(h, 1.0f / sqrtf(l2));
                float a2 = b->alpha * b->alpha, pr;
                float fr = ggx_reflect_m(a2, wo, wi, h, &pr);
                if (use & (1u << SP__LOBE_SPECULAR)) {
                    sp__v3 F = specular_fresnel(b, sp__v3_dot(wi, h));
                    f = sp__v3_add(f, sp__v3_scale(sp__v3_mul(s->w[SP__LOBE_SPECULAR], F), fr));
                    p += s->p[SP__LOBE_SPECULAR] * pr;
                }
                if (use & (1u << SP__LOBE_GLASS_REFLECT)) {
                    f = sp__v3_add(f, sp__v3_scale(s->w[SP__LOBE_GLASS_REFLECT], fr));
                    p += s->p[SP__LOBE_GLASS_REFLECT] * pr;
                }
            }
        }
    } else if (wi.z <= -EPS_COS) {
        if (use & (1u << SP__LOBE_GLASS_REFRACT)) {
            sp__v3 m;
            if (refraction_half(s->eta, wo, wi, &m)) {
                float pt, ft = ggx_refract_m(b->alpha * b->alpha, s->eta, wo, wi, m, &pt);
                f = sp__v3_add(f, sp__v3_scale(s->w[SP__LOBE_GLASS_REFRACT], ft));
                p += s->p[SP__LOBE_GLASS_REFRACT] * pt;
            }
        }
    }
    *pdf = p;
    return f;
}

static inline int usable_dir(sp__v3 w)
{
    return isfinite(w.x) && isfinite(w.y) && isfinite(w.z);
}

sp__v3 sp__bsdf_eval(const sp__bsdf *b, sp__v3 wo, sp__v3 wi, float *pdf)
{
    float dummy;
    if (!pdf)
        pdf = &dummy;
    *pdf = 0.0f;
    side s;
    if (!side_setup(b, wo, &s) || !s.lobes || !usable_dir(wi))
        return splat(0.0f);
    wi.z *= s.flip;
    return eval_lobes(b, &s, ~0u, wi, pdf);
}

/* Refraction of wo (wo.m > 0) through the plane of normal m: Cycles
 * fresnel_dielectric's transmitted direction.  0 on total internal
 * reflection. */
static int refract_dir(sp__v3 wo, sp__v3 m, float eta, sp__v3 *wt)
{
    float c = sp__v3_dot(m, wo);
    if (!(c > 0.0f))
        return 0;
    float neta = 1.0f / eta;
    float arg = 1.0f - neta * neta * (1.0f - c * c);
    if (!(arg > 0.0f))
        return 0;
    float nk = neta * c - sqrtf(arg);
    *wt = sp__v3_normalize(sp__v3_add(sp__v3_scale(wo, -neta), sp__v3_scale(m, nk)));
    return 1;
}

static sp__v3 sample_fail(const side *s, int ok, sp__v3 *wi, float *pdf, unsigned *flags)
{
    *pdf = 0.0f;
    *flags = 0;
    if (ok)
        *wi = sp__v3_make(-s->wo.x, -s->wo.y, s->wo.z * s->flip);
    else
        *wi = sp__v3_make(0.0f, 0.0f, 1.0f);
    return splat(0.0f);
}

sp__v3 sp__bsdf_sample(const sp__bsdf *b, sp__v3 wo, const float u[3], sp__v3 *wi, float *pdf,
                       unsigned *flags)
{
    side s;
    int ok = side_setup(b, wo, &s);
    if (!ok || !s.lobes)
        return sample_fail(&s, ok, wi, pdf, flags);
    float u0 = clamp01(u[0]), u1 = clamp01(u[1]), u2 = clamp01(u[2]);

    /* pick the lobe: the first k with u0 < cdf(k) among the present ones */
    int k = -1;
    float cdf = 0.0f;
    for (int j = 0; j < SP__LOBE_COUNT; j++) {
        if (!(s.lobes & (1u << j)))
            continue;
        k = j;
        cdf += s.p[j];
        if (u0 < cdf)
            break;
    }
    if (k < 0)
        return sample_fail(&s, ok, wi, pdf, flags);

    const sp__v3 o = s.wo;
    const unsigned bit = 1u << k;
    const float a2 = b->alpha * b->alpha;
    sp__v3 d;

    if (s.delta & bit) {
        /* Delta lobes: the throughput is the closure weight times its
         * Fresnel color (Cycles' singular case: eval 1e6 F, pdf 1e6). */
        sp__v3 t;
        if (k == SP__LOBE_GLASS_REFRACT) {
            if (!refract_dir(o, sp__v3_make(0.0f, 0.0f, 1.0f), s.eta, &d) || !(d.z <= -EPS_COS))
                return sample_fail(&s, ok, wi, pdf, flags);
            t = s.w[k];
            *flags = SP__BSDF_TRANSMIT | SP__BSDF_SPECULAR;
        } else {
            d = sp__v3_make(-o.x, -o.y, o.z);
            t = s.w[k];
            if (k == SP__LOBE_SPECULAR)
                t = sp__v3_mul(t, specular_fresnel(b, o.z));
            *flags = SP__BSDF_REFLECT | SP__BSDF_SPECULAR;
        }
        *pdf = s.p[k];
        *wi = sp__v3_make(d.x, d.y, d.z * s.flip);
        return sp__v3_scale(t, 1.0f / s.p[k]);
    }

    /* Non-delta: the chosen lobe's f |cos| and pdf from the sampled
     * microfacet, the others' by evaluation; weight = sum f |cos| / sum pdf. */
    sp__v3 fc; /* f |cos| of lobe k, times its closure weight */
    float pk;  /* its pdf */
    if (k == SP__LOBE_DIFFUSE) {
        float x, y;
        concentric_disk(u1, u2, &x, &y);
        d = sp__v3_make(x, y, sqrtf(sp__fmaxf(0.0f, 1.0f - x * x - y * y)));
        if (!(d.z >= EPS_COS))
            return sample_fail(&s, ok, wi, pdf, flags);
        fc = sp__v3_scale(s.w[k], diffuse_f(b->diffuse_roughness, o, d) * d.z *
                                      bump_term(b, s.flip, d));
        pk = d.z * SP__INV_PI;
        *flags = SP__BSDF_REFLECT | SP__BSDF_DIFFUSE;
    } else if (b->multi & bit) {
        /* Multiscatter GGX: the walk; its throughput times Cycles' pdf
         * stands for f |cos| (bsdf_microfacet_multi_ggx(_glass)_sample) */
        sp__mf_rng r = {sp__mf_seed(b->seed, (uint32_t)k + 8u,
                                    sp__mf_float_bits(u1) ^ 0x51ed270bu,
                                    sp__mf_float_bits(u2) ^ (sp__mf_float_bits(o.z) * 0x85ebca77u))};
        float a = multi_alpha(b);
        sp__mf_fresnel fr = multi_fresnel(b, &s, k);
        sp__v3 base = saturate3(b->glass_color), T;
        if (k == SP__LOBE_SPECULAR) {
            T = sp__mf_glossy_sample(o, a, a, base, &fr, &r, &d);
            if (!(d.z >= EPS_COS))
                return sample_fail(&s, ok, wi, pdf, flags);
            pk = sp__mf_glossy_pdf(o, d, a, a);
            *flags = SP__BSDF_REFLECT | SP__BSDF_GLOSSY;
        } else {
            T = sp__mf_glass_sample(o, a, s.eta, base, &fr, &r, &d);
            if (!(fabsf(d.z) >= EPS_COS))
                return sample_fail(&s, ok, wi, pdf, flags);
            pk = sp__mf_glass_pdf(o, d, a, s.eta);
            *flags = (d.z > 0.0f ? SP__BSDF_REFLECT : SP__BSDF_TRANSMIT) | SP__BSDF_GLOSSY;
        }
        if (!(sp__v3_max_component(T) > 0.0f) || !(pk > 0.0f) || !isfinite(pk))
            return sample_fail(&s, ok, wi, pdf, flags);
        fc = sp__v3_scale(sp__v3_mul(s.w[k], T), pk);
    } else {
        sp__v3 m = ggx_sample_vndf(o, b->alpha, u1, u2);
        float cos_mo = sp__v3_dot(m, o);
        if (!(m.z > 0.0f) || !(cos_mo > 0.0f))
            return sample_fail(&s, ok, wi, pdf, flags);
        if (k == SP__LOBE_GLASS_REFRACT) {
            if (!refract_dir(o, m, s.eta, &d) || !(d.z <= -EPS_COS) || !(sp__v3_dot(m, d) < 0.0f))
                return sample_fail(&s, ok, wi, pdf, flags);
            float ft = ggx_refract_m(a2, s.eta, o, d, m, &pk);
            fc = sp__v3_scale(s.w[k], ft * fabsf(d.z));
            *flags = SP__BSDF_TRANSMIT | SP__BSDF_GLOSSY;
        } else {
            d = sp__v3_sub(sp__v3_scale(m, 2.0f * cos_mo), o);
            if (!(d.z >= EPS_COS))
                return sample_fail(&s, ok, wi, pdf, flags);
            float fr = ggx_reflect_m(a2, o, d, m, &pk);
            sp__v3 F = k == SP__LOBE_SPECULAR ? specular_fresnel(b, cos_mo) : splat(1.0f);
            fc = sp__v3_scale(sp__v3_mul(s.w[k], F), fr * d.z);
            *flags = SP__BSDF_REFLECT | SP__BSDF_GLOSSY;
        }
    }
    float po;
    sp__v3 fo = eval_lobes(b, &s, ~bit, d, &po);
    float p = s.p[k] * pk + po;
    if (!(p > 0.0f) || !isfinite(p))
        return sample_fail(&s, ok, wi, pdf, flags);
    sp__v3 weight = sp__v3_scale(sp__v3_add(fc, sp__v3_scale(fo, fabsf(d.z))), 1.0f / p);
    if (!usable_dir(weight))
        return sample_fail(&s, ok, wi, pdf, flags);
    *pdf = p;
    *wi = sp__v3_make(d.x, d.y, d.z * s.flip);
    return weight;
}

/* ------------------------------------------------------------------ */
/* Albedo                                                             */

void sp__bsdf_albedo_parts(const sp__bsdf *b, sp__v3 wo, sp__v3 *diffuse_like,
                           sp__v3 *specular_like, float *nonspecular_fraction)
{
    sp__v3 dl = splat(0.0f), sl = splat(0.0f);
    float sw_all = 0.0f, sw_diff = 0.0f;
    side s;
    /* The albedo only depends on wo through N.wo; use |wo.z| but keep
     * horizon directions finite (cos -> 0: full Fresnel reflection). */
    float cz = fabsf(wo.z);
    if (!(cz <= 1.0f))
        cz = isfinite(wo.z) ? 1.0f : 0.0f;
    sp__v3 wn = sp__v3_make(sqrtf(sp__fmaxf(0.0f, 1.0f - cz * cz)), 0.0f, sp__fmaxf(cz, EPS_COS));
    if (!side_setup(b, sp__v3_make(wn.x, wn.y, wo.z < 0.0f ? -wn.z : wn.z), &s))
        s.lobes = 0;
    for (int k = 0; k < SP__LOBE_COUNT; k++) {
        if (!(s.lobes & (1u << k)))
            continue;
        sp__v3 a = s.w[k];
        if (k == SP__LOBE_SPECULAR)
            a = sp__v3_mul(a, specular_fresnel(b, s.wo.z));
        int diffuse = k == SP__LOBE_DIFFUSE || b->alpha * b->alpha > 0.075f * 0.075f;
        if (diffuse) {
            dl = sp__v3_add(dl, a);
            sw_diff += s.sw[k];
        } else {
            sl = sp__v3_add(sl, a);
        }
        sw_all += s.sw[k];
    }
    if (diffuse_like)
        *diffuse_like = dl;
    if (specular_like)
        *specular_like = sl;
    if (nonspecular_fraction)
        *nonspecular_fraction = sw_all > 0.0f ? sw_diff / sw_all : 1.0f;
}

sp__v3 sp__bsdf_albedo(const sp__bsdf *b, sp__v3 wo)
{
    sp__v3 d, s;
    sp__bsdf_albedo_parts(b, wo, &d, &s, NULL);
    return sp__v3_add(d, s);
}
