/*
 * closure.h - the closures of a shader graph at one shading point and their
 * weighted mixture (docs/format-graph.md "Closures", docs/bsdf.md).  The VM
 * (svm.h) writes closure descriptions (sp__closure_desc: type, weight,
 * normal, parameters); sp__mix_build() turns them into an sp__mix, which the
 * path tracer samples and evaluates like one BSDF, in WORLD space.
 *
 * Closures (Cycles 3.4 closure in brackets):
 *   PRINCIPLED   the Principled BSDF of bsdf.h (principled v1 subset)
 *   DIFFUSE      Lambert, Oren-Nayar for roughness > 0 [bsdf_oren_nayar]
 *   GLOSSY       microfacet reflection, no Fresnel, GGX or Beckmann, with
 *                anisotropy; roughness 0 or "SHARP": a mirror [bsdf_microfacet_*];
 *                Multiscatter GGX: the random walk of microfacet_multi.h
 *                [bsdf_microfacet_multi_ggx]
 *   REFRACTION   microfacet refraction only [*_refraction_setup]
 *   GLASS        reflection weighted by F(N.wo), refraction by 1 - F (macro
 *                Fresnel split, as 3.4's svm_node_closure_bsdf glass case);
 *                Multiscatter GGX: one closure, the dielectric random walk
 *                with the Fresnel of each microfacet [bsdf_microfacet_multi_ggx_glass]
 *   TRANSLUCENT  Lambert on the far side [bsdf_translucent]
 *   TRANSPARENT  straight through, a delta lobe [bsdf_transparent]
 *   VELVET       Ashikhmin velvet (Velvet, 3.4's Sheen-like) [bsdf_ashikhmin_velvet]
 * Emission and Holdout are not BSDFs: the VM sums them separately.
 *
 * A mixture holds at most SP__MIX_MAX closures (later ones are dropped;
 * sp__mix_build returns how many).  One-sample MIS over the closures, as Cycles'
 * _shader_bsdf_multi_eval: a closure is picked by its sample weight
 * (the average of its weight colour), a direction sampled from it, and the
 * returned value and density are those of the whole mixture (delta lobes
 * excepted, as in bsdf.h).  A Multiscatter GGX closure is stochastic
 * (Cycles' SD_BSDF_NEEDS_LCG): its eval is an unbiased estimate, its pdf
 * Cycles' approximation, and when it is the sampled closure its own part of
 * the value is the walk's throughput times that pdf (Cycles'
 * bsdf_microfacet_multi_ggx_sample: eval = throughput * pdf), the other
 * closures' parts their evals.  An anisotropic Beckmann closure is sampled as
 * in Cycles 3.4 (an isotropic lobe of alpha_x, weighted by the anisotropic
 * G1(wi); its sampled part of the value likewise that weight times its pdf),
 * so the expected image is Cycles' (docs/bsdf.md).
 *
 * Pure but for one table built once on first use (Cycles 3.4's Beckmann
 * slope table, thread-safe); no allocation.  Directions are world space,
 * unit, pointing away from the surface; wo towards the viewer.
 */
#ifndef SP_SHADER_CLOSURE_H
#define SP_SHADER_CLOSURE_H

#include <stdint.h>

#include "render/bsdf.h"
#include "render/vecmath.h"

#define SP__MIX_MAX 8

typedef enum sp__closure_type {
    SP__CL_PRINCIPLED = 0,
    SP__CL_DIFFUSE,
    SP__CL_GLOSSY,
    SP__CL_REFRACTION,
    SP__CL_GLASS,
    SP__CL_TRANSLUCENT,
    SP__CL_TRANSPARENT,
    SP__CL_VELVET
} sp__closure_type;

typedef enum sp__microfacet {
    SP__MF_GGX = 0,
    SP__MF_BECKMANN,
    SP__MF_SHARP,        /* delta */
    SP__MF_MULTI_GGX     /* Multiscatter GGX (microfacet_multi.h): Glossy,
                            Anisotropic, Glass; the Principled BSDF */
} sp__microfacet;

/* What the VM writes for one closure. */
typedef struct sp__closure_desc {
    sp__closure_type type;
    sp__v3 weight;           /* colour x mix weights (x Color for non-principled) */
    sp__v3 N;                /* unit, world; the side of the true normal */
    int mapped;              /* N differs from the interpolated normal (bump
                                shadowing of diffuse lobes, as bsdf.h) */
    sp__bsdf_params p;       /* PRINCIPLED: all; others: roughness, ior */
    sp__microfacet distribution;
    float anisotropy;        /* GLOSSY: -1..1 */
    sp__v3 T;                /* GLOSSY anisotropic: unit tangent, world */
    sp__v3 color;            /* GLOSSY, GLASS: the node's Color (Multiscatter GGX
                                weights each further bounce by it) */
} sp__closure_desc;

typedef struct sp__closure {
    sp__closure_type type;
    sp__v3 weight;
    float sample_weight;     /* average of weight (x Fresnel estimate for glass) */
    sp__frame frame;         /* z = N */
    sp__microfacet dist;     /* GGX, BECKMANN or SHARP */
    int multi;               /* GLOSSY, GLASS: Multiscatter GGX (dist GGX) */
    sp__v3 color;            /* multi: saturate(Color) */
    float ax, ay;            /* microfacet alphas */
    int beck_aniso;          /* GLOSSY Beckmann with ax != ay: sampled as
                                Cycles 3.4 does, as an isotropic lobe of ax
                                weighted by the anisotropic G1(wi) (closure.c) */
    float ior;
    float sigma;             /* DIFFUSE: Oren-Nayar sigma; VELVET: sigma */
    float on_a, on_b;        /* Oren-Nayar A, B (divided by pi) */
    int bump;                /* bump shadowing for diffuse lobes */
    sp__v3 ng;               /* geometric normal in this frame */
    sp__bsdf bsdf;           /* PRINCIPLED */
} sp__closure;

typedef struct sp__mix {
    int count;
    uint32_t seed;           /* Multiscatter GGX walks: a hash of the shading
                                point (Ng, wo); eval and sample hash it with
                                the closure, wi or u (pure functions) */
    float total;             /* sum of sample weights */
    sp__closure c[SP__MIX_MAX];
} sp__mix;

/* Build the mixture of n descriptions; Ng is the true normal (unit, world,
 * outward) and wo the view direction (for the glass Fresnel split).
 * Closures with a weight <= 1e-6 are left out; beyond SP__MIX_MAX the rest
 * are dropped (returns how many). */
int sp__mix_build(sp__mix *m, const sp__closure_desc *d, int n, sp__v3 Ng, sp__v3 wo);

/* As sp__bsdf_eval / sp__bsdf_sample (bsdf.h), in world space, except
 * that sp__mix_eval returns f |cos| summed over the closures, each cosine
 * against its own normal (Cycles' convention): the closures may have
 * different normals.  sp__mix_sample's value is f |cos| / pdf as in bsdf.h. */
sp__v3 sp__mix_eval(const sp__mix *m, sp__v3 wo, sp__v3 wi, float *pdf);
sp__v3 sp__mix_sample(const sp__mix *m, sp__v3 wo, const float u[3], sp__v3 *wi, float *pdf,
                      unsigned *flags);
/* The albedo pass: the sum of the closures' albedos (weight x the lobe's
 * Fresnel colour at wo, as sp__bsdf_albedo). */
sp__v3 sp__mix_albedo(const sp__mix *m, sp__v3 wo);

#endif
