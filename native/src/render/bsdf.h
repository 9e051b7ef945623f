/*
 * bsdf.h - the surface BSDF of the path tracer: Blender 3.4 Cycles'
 * Principled BSDF (v1) restricted to base color, metallic, roughness,
 * specular, IOR and transmission, with the node's defaults for everything
 * else (distribution GGX, specular tint 0, anisotropic 0, sheen 0,
 * clearcoat 0, subsurface 0, transmission roughness 0); a graph's Principled
 * node may switch the microfacet lobes to Multiscatter GGX
 * (sp__bsdf_set_multiscatter).  Internal (sp__).  The model, its formulas and
 * the Cycles functions it follows are in docs/bsdf.md.
 *
 * Lobes (Cycles closures), with w = weight, m = metallic, t = transmission:
 *
 *   diffuse        base_color (1-m)(1-t)    Principled diffuse (Burley 2015
 *                                           split, "full": Lambert-like part
 *                                           + retro-reflection)
 *   specular       (1 - (1-m) t)            GGX reflection, Fresnel: the
 *                                           dielectric curve of the IOR that
 *                                           gives F0 = 0.08 specular, remapped
 *                                           to start at F0 color
 *                                           0.08 specular (1-m) + base_color m
 *   glass reflect  (1-m) t F(N.wo)          GGX reflection (white)
 *   glass refract  (1-m) t (1-F(N.wo)) base GGX refraction, eta = IOR
 *
 * F(N.wo) is the dielectric Fresnel of the macro surface at the view
 * direction.  alpha = roughness^2 for all microfacet lobes.
 *
 * Conventions.  Everything is in the shading frame: z is the shading normal,
 * oriented as the surface's outward (front) side.  Directions point away
 * from the surface; wo is towards the viewer.  wo.z < 0 means the surface is
 * seen from behind (from inside a glass object): the frame is mirrored so
 * that the BSDF sees its normal on the viewer's side, as Cycles does for
 * backfacing hits, and the glass eta becomes 1/IOR.  Opaque lobes are
 * therefore two-sided.  Directions within 1e-7 of the horizon (|z|) give
 * zero (no NaN/Inf).
 *
 * All functions are pure: no global state, no randomness inside (the random
 * numbers are passed in), no allocation.  sp__bsdf is a plain value built by
 * sp__bsdf_init(); it may be shared between threads.
 */
#ifndef SP_BSDF_H
#define SP_BSDF_H

#include <stdint.h>

#include "render/vecmath.h"

/* Flags of a sample. */
#define SP__BSDF_REFLECT 1u   /* wi on the side of wo */
#define SP__BSDF_TRANSMIT 2u  /* wi on the other side */
#define SP__BSDF_SPECULAR 4u  /* from a delta lobe: *pdf is a discrete probability */
#define SP__BSDF_DIFFUSE 8u   /* from the diffuse lobe (Cycles LABEL_DIFFUSE) */
#define SP__BSDF_GLOSSY 16u   /* from a rough microfacet lobe (LABEL_GLOSSY) */
#define SP__BSDF_STRAIGHT 32u /* a Transparent closure: straight on (Cycles' transparent
                                 bounce, which keeps the ray's type and MIS state) */

/* Microfacet lobes with alpha^2 <= this are delta lobes (Cycles:
 * alpha_x * alpha_y <= 1e-7f, i.e. roughness <= 0.0178). */
#define SP__BSDF_DELTA_ALPHA2 1e-7f

/* The lobes, in sampling order. */
enum {
    SP__LOBE_DIFFUSE = 0,
    SP__LOBE_SPECULAR,
    SP__LOBE_GLASS_REFLECT,
    SP__LOBE_GLASS_REFRACT,
    SP__LOBE_COUNT
};

/* The per-hit parameters, textures already resolved (linear RGB). */
typedef struct sp__bsdf_params {
    sp__v3 base_color;  /* >= 0 */
    float metallic;     /* 0..1 */
    float roughness;    /* 0..1, Blender's (perceptual) roughness */
    float specular;     /* 0..1 (values above 1 are accepted, up to 10) */
    float ior;          /* > 0, normally >= 1 */
    float transmission; /* 0..1 */
} sp__bsdf_params;

/* Precomputed by sp__bsdf_init(); treat as opaque. */
typedef struct sp__bsdf {
    unsigned lobes;          /* bit (1 << SP__LOBE_x) for each lobe present */
    unsigned delta;          /* bit for each lobe that is a delta lobe */
    sp__v3 diffuse_weight;   /* base_color (1-m)(1-t) */
    float diffuse_roughness; /* roughness (not squared), for the diffuse */
    float specular_weight;   /* 1 - (1-m) t */
    sp__v3 cspec0;           /* saturate(0.08 specular (1-m) + base_color m) */
    float specular_eta;      /* 2 / (1 - sqrt(0.08 specular)) - 1 */
    float specular_f0;       /* fresnel(1, specular_eta) = 0.08 specular */
    float glass_weight;      /* (1-m) t */
    sp__v3 glass_color;      /* base_color: the refraction tint */
    float ior;               /* max(ior, 1e-5): eta seen from the front */
    float alpha;             /* saturate(roughness^2) */
    int bump;                /* set by sp__bsdf_set_geometric_normal */
    sp__v3 ng;               /* the true normal in the shading frame */
    unsigned multi;          /* lobes that are Multiscatter GGX (sp__bsdf_set_multiscatter) */
    uint32_t seed;           /* their random walks' seed */
} sp__bsdf;

void sp__bsdf_init(sp__bsdf *b, const sp__bsdf_params *p);

/* The Principled BSDF's distribution Multiscatter GGX (Cycles 3.4's
 * svm_node_closure_bsdf): the specular lobe becomes the conductor random
 * walk with the Principled Fresnel at every microfacet (colour base_color,
 * cspec0) when roughness > 0.075, and the two glass lobes one dielectric
 * random walk (colour base_color, white cspec0, sample weight the glass
 * weight) when roughness > 0.05 (render/shader/microfacet_multi.h).  Their
 * eval is then an unbiased estimate and their pdf Cycles' approximation;
 * `seed` seeds the walks (eval hashes it with wi, sample with u).  Call
 * after sp__bsdf_init(), before sp__bsdf_blur(). */
void sp__bsdf_set_multiscatter(sp__bsdf *b, uint32_t seed);

/* For a normal-mapped (or bumped) shading normal: the true geometric
 * normal, unit, in the shading frame (on the side of +z).  The diffuse lobe
 * is then weighted by Cycles' bump shadowing term (Chiang et al. 2019,
 * bump_shadowing_term in Cycles 3.4's bsdf.h):
 *   g = (Ng.wi) / ((N.wi)(Ng.N)),  1 for g >= 1, 0 for g < 0,
 *   -g^3 + g^2 + g between,
 * in eval and in sample alike.  Not called: no such term (plain smooth
 * shading, as Cycles when the closure normal is the interpolated one). */
void sp__bsdf_set_geometric_normal(sp__bsdf *b, sp__v3 ng_local);

/* The BSDF value f(wo, wi) (|cos theta_i| NOT included) summed over the
 * non-delta lobes, and in *pdf (may be NULL) the solid-angle density with
 * which sp__bsdf_sample() produces wi from those lobes (delta lobes add
 * nothing to either). */
sp__v3 sp__bsdf_eval(const sp__bsdf *b, sp__v3 wo, sp__v3 wi, float *pdf);

/* Sample wi from u[0..2] in [0,1): u[0] picks a lobe (with Cycles' sample
 * weights), u[1], u[2] the direction.  Returns the weight
 * f(wo, wi) |cos theta_i| / pdf and writes wi, *pdf and *flags
 * (SP__BSDF_* bits).
 *  - Non-delta sample: *pdf is the combined density of all non-delta lobes
 *    (the same as sp__bsdf_eval() gives for this wi) and the weight is the
 *    combined f * |cos| / pdf (one-sample MIS over the lobes, as Cycles).
 *  - Delta sample (SP__BSDF_SPECULAR): *pdf is the probability of having
 *    picked that lobe (not a density: do not use it for MIS) and the weight
 *    is the lobe's throughput divided by it.
 *  - Failure (direction below the surface, total internal reflection on the
 *    sampled microfacet, nothing to sample): returns 0, *pdf = 0,
 *    *flags = 0 and *wi = the mirror direction (finite).  End the path. */
sp__v3 sp__bsdf_sample(const sp__bsdf *b, sp__v3 wo, const float u[3], sp__v3 *wi, float *pdf,
                       unsigned *flags);

/* The "albedo" of the surface seen from wo, for the albedo pass: the sum
 * over the lobes of the lobe's weight times its Fresnel color at the macro
 * normal (Cycles' closure albedo used by the denoising albedo pass):
 *
 *   base_color (1-m)(1-t)                                     diffuse
 * + (1 - (1-m) t) [cspec0 (1 - FH) + FH],
 *       FH = (F(N.wo, specular_eta) - F0) / (1 - F0)          specular
 * + (1-m) t F(N.wo, eta)                                      glass reflect
 * + (1-m) t max(1e-4, 1 - F(N.wo, eta)) base_color            glass refract
 *
 * i.e. the diffuse color plus the (Fresnel-weighted) specular tint.  It is
 * not the integral of f |cos| (single-scatter GGX loses energy at high
 * roughness; the principled diffuse is not exactly 1 for white). */
sp__v3 sp__bsdf_albedo(const sp__bsdf *b, sp__v3 wo);

/* The same split the way Cycles' denoising albedo splits it: lobes with
 * alpha^2 > 0.075^2 (and the diffuse) go to *diffuse_like, the others
 * (near-specular) to *specular_like; *nonspecular_fraction is the share of
 * the sample weight held by the former.  Cycles writes the albedo at this
 * hit when nonspecular_fraction > 0.25 (albedo = the sum of both parts
 * times the path's specular throughput), else it multiplies the throughput
 * by *specular_like and waits for the next hit.  Any pointer may be NULL. */
void sp__bsdf_albedo_parts(const sp__bsdf *b, sp__v3 wo, sp__v3 *diffuse_like,
                           sp__v3 *specular_like, float *nonspecular_fraction);

/* Cycles' "Filter Glossy" regularisation (bsdf_microfacet_ggx_blur):
 * alpha = max(alpha, alpha_min) for the microfacet lobes (the diffuse is
 * unchanged).  Cycles calls it at a hit with
 *   blur_pdf = filter_glossy * min_ray_pdf of the path so far,
 *   alpha_min = 0.5 sqrt(1 - blur_pdf) when blur_pdf < 1
 * (filter_glossy defaults to 1.0 in Blender).  Note that alpha_min is an
 * alpha, not a roughness.  Call after sp__bsdf_init(). */
void sp__bsdf_blur(sp__bsdf *b, float alpha_min);

/* 1 when every lobe present is a delta lobe (light sampling is useless). */
int sp__bsdf_is_delta(const sp__bsdf *b);

/* Building blocks, exposed for tests and for the renderer.
 * Dielectric Fresnel reflectance of unpolarised light, cos of the angle to
 * the normal and relative eta (Cycles fresnel_dielectric_cos); 1 on total
 * internal reflection. */
float sp__fresnel_dielectric(float cos_i, float eta);
/* GGX normal distribution D(m) for alpha^2 = a2, m a unit vector in the
 * shading frame, and the Smith Lambda of direction w (height-correlated
 * G = 1 / (1 + Lambda(wo) + Lambda(wi)), G1 = 1 / (1 + Lambda)). */
float sp__ggx_D(sp__v3 m, float a2);
float sp__ggx_lambda(sp__v3 w, float a2);

#endif
