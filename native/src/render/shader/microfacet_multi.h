/*
 * microfacet_multi.h - Multiscatter GGX: the multiple-scattering microfacet
 * BSDFs of Heitz, Hanika, d'Eon and Dachsbacher 2016 ("Multiple-Scattering
 * Microfacet BSDFs with the Smith Model"), as Cycles 3.4 builds them
 * (kernel/closure/bsdf_microfacet_multi.h and _impl.h): a random walk on the
 * GGX microsurface (Smith's uncorrelated height distribution, uniform
 * heights in [-1, 1], visible-normal sampling of the slopes), for a
 * conductor (Glossy / Anisotropic, Principled specular) and for a dielectric
 * (Glass, Principled transmission) with the dielectric Fresnel at every
 * microfacet.  docs/bsdf.md "Multiscatter GGX" describes the model and what
 * Cycles does that Heitz et al. do not.
 *
 * Conventions: a local frame, z the macro normal; every direction is unit
 * and points away from the surface; `v` is the view direction (towards the
 * camera: the walk starts there), `l` the light direction.  The functions
 * take the macro surface as seen from v: v.z > 0 (mirror the frame first
 * for a back-side view; eta is then 1/IOR).
 *
 * Randomness: the walk is stochastic.  Its random numbers come from an
 * explicit state (sp__mf_rng, Cycles' LCG) that the caller seeds, e.g. from
 * the path's sampler dimensions or a hash of the shading point
 * (sp__mf_seed), so results are a pure function of the inputs.
 *
 *  - eval returns an unbiased estimate of f(v, l) |l.z| (the cosine
 *    INCLUDED, Cycles' convention): the single-scattering part analytically,
 *    the higher orders by one random walk;
 *  - sample returns the walk's throughput (an estimate of f |l.z| / p with p
 *    the walk's true, unknown density) and the direction in *l;
 *  - pdf is Cycles' approximation of the walk's density (single-scatter VNDF
 *    density weighted by the single-scatter albedo plus a cosine lobe for the
 *    rest), for MIS; it is exact neither for eval nor for sample, which
 *    Cycles accepts (MIS stays unbiased with any pdf used consistently).
 *
 * Fresnel (Principled): with fr != NULL every microfacet reflection is
 * weighted by Cycles' interpolate_fresnel_color (the dielectric Fresnel of
 * fr->eta remapped from fr->F0 .. 1 to cspec0 .. 1), refractions by
 * `color`; with fr == NULL (Glossy, Anisotropic, Glass nodes) every bounce
 * after the first is weighted by `color` (the first is the closure weight).
 * Colours are clamped to [0, 1] by the caller (Cycles' setup does).
 *
 * All pure and thread-safe; no allocation.
 */
#ifndef SP_SHADER_MICROFACET_MULTI_H
#define SP_SHADER_MICROFACET_MULTI_H

#include <stdint.h>

#include "render/vecmath.h"

/* Cycles' LCG: state = 1103515245 state + 12345. */
typedef struct sp__mf_rng {
    uint32_t state;
} sp__mf_rng;

/* A seed from four words (a 32-bit integer hash, order dependent). */
uint32_t sp__mf_seed(uint32_t a, uint32_t b, uint32_t c, uint32_t d);
/* The bits of a float, for sp__mf_seed. */
uint32_t sp__mf_float_bits(float f);
/* The next number in [0, 1). */
float sp__mf_rand(sp__mf_rng *r);

/* Principled's Fresnel (Cycles FresnelPrincipledV1): eta of the microfacet
 * reflection, F0 = fresnel_dielectric_cos(1, eta), cspec0 the colour at
 * normal incidence. */
typedef struct sp__mf_fresnel {
    float eta;
    float F0;
    sp__v3 cspec0;
} sp__mf_fresnel;

/* Alphas: Cycles clamps them to [1e-4, 1] (bsdf_microfacet_multi_ggx_setup);
 * the glass is isotropic (ay = ax).  The functions below expect clamped
 * values; sp__mf_clamp_alpha does it. */
float sp__mf_clamp_alpha(float a);

/* Conductor (reflection only). */
sp__v3 sp__mf_glossy_eval(sp__v3 v, sp__v3 l, float ax, float ay, sp__v3 color,
                          const sp__mf_fresnel *fr, sp__mf_rng *rng);
sp__v3 sp__mf_glossy_sample(sp__v3 v, float ax, float ay, sp__v3 color, const sp__mf_fresnel *fr,
                            sp__mf_rng *rng, sp__v3 *l);
/* Cycles mf_ggx_pdf / mf_ggx_aniso_pdf. */
float sp__mf_glossy_pdf(sp__v3 v, sp__v3 l, float ax, float ay);

/* Dielectric (reflection and refraction); eta = IOR below over above the
 * surface as seen from v (1/IOR from inside). */
sp__v3 sp__mf_glass_eval(sp__v3 v, sp__v3 l, float alpha, float eta, sp__v3 color,
                         const sp__mf_fresnel *fr, sp__mf_rng *rng);
sp__v3 sp__mf_glass_sample(sp__v3 v, float alpha, float eta, sp__v3 color,
                           const sp__mf_fresnel *fr, sp__mf_rng *rng, sp__v3 *l);
/* Cycles mf_glass_pdf. */
float sp__mf_glass_pdf(sp__v3 v, sp__v3 l, float alpha, float eta);

/* Cycles' fits of the single-scattering albedo of GGX reflection (of the
 * alpha) and transmission (of alpha and IOR), used by the pdfs. */
float sp__mf_ggx_albedo(float alpha);
float sp__mf_ggx_transmission_albedo(float alpha, float ior);

#endif
