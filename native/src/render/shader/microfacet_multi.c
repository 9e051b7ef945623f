/*
 * microfacet_multi.c - Multiscatter GGX (microfacet_multi.h).  Written from
 * Heitz et al. 2016 and its supplemental implementation as Cycles 3.4 uses
 * them (bsdf_microfacet_multi.h, bsdf_microfacet_multi_impl.h): the same
 * walk, the same clamps and thresholds, the same approximate pdfs, and the
 * same deviations from the paper (noted where they occur), so that the
 * expected values are Cycles'.
 *
 * Inside the walk, as in the paper: `wr` is the direction the walk travels
 * in (pointing INTO the microsurface at the start: -v), `hr` the height
 * (uniform in [-1, 1], C1 its CDF), `lambda_r` Smith's Lambda of wr (< 0 for
 * downward directions), `G1_r` the probability of leaving the surface from
 * hr along wr.  A refraction swaps the roles of the two sides: the walk then
 * continues in a mirrored frame (wr, hr negated) so that "up" is always the
 * side the walk is on.
 */
#include <math.h>
#include <stddef.h>

#include "render/bsdf.h"
#include "render/shader/microfacet_multi.h"

#define MF_ORDERS 10 /* Cycles: at most 10 bounces */

static inline float sat(float x) { return x < 0.0f ? 0.0f : x > 1.0f ? 1.0f : x; }
static inline sp__v3 splat3(float v) { return sp__v3_make(v, v, v); }
static inline float safe_sqrt(float x) { return x > 0.0f ? sqrtf(x) : 0.0f; }

/* --- random numbers -------------------------------------------------------- */

static uint32_t mix32(uint32_t h)
{
    /* the murmur3 finaliser */
    h ^= h >> 16;
    h *= 0x85ebca6bu;
    h ^= h >> 13;
    h *= 0xc2b2ae35u;
    h ^= h >> 16;
    return h;
}

uint32_t sp__mf_seed(uint32_t a, uint32_t b, uint32_t c, uint32_t d)
{
    uint32_t h = mix32(a ^ 0x9e3779b9u);
    h = mix32(h ^ (b + 0x7f4a7c15u));
    h = mix32(h ^ (c + 0x2545f491u));
    h = mix32(h ^ (d + 0x6a09e667u));
    return h;
}

uint32_t sp__mf_float_bits(float f)
{
    union {
        float f;
        uint32_t u;
    } x;
    x.f = f;
    return x.u;
}

float sp__mf_rand(sp__mf_rng *r)
{
    r->state = 1103515245u * r->state + 12345u;
    /* the top 24 bits: exactly representable, < 1 */
    return (float)(r->state >> 8) * (1.0f / 16777216.0f);
}

float sp__mf_clamp_alpha(float a)
{
    if (!(a >= 1e-4f))
        return 1e-4f;
    return a > 1.0f ? 1.0f : a;
}

/* --- the GGX microsurface ------------------------------------------------------ */

/* D(m), isotropic (Cycles' D_ggx in the multi file: no test of m.z; the
 * walk only passes upper-hemisphere normals). */
static float D_iso(sp__v3 m, float a)
{
    float z2 = m.z * m.z, a2 = a * a;
    float t = (1.0f - z2) + a2 * z2;
    return a2 / sp__fmaxf(SP__PI * t * t, 1e-7f);
}

static float D_aniso(sp__v3 m, float ax, float ay)
{
    float sx = m.x / ax, sy = m.y / ay;
    float t = m.z * m.z + sx * sx + sy * sy;
    return 1.0f / sp__fmaxf(SP__PI * t * t * ax * ay, 1e-7f);
}

static float D_of(sp__v3 m, float ax, float ay)
{
    return ax == ay ? D_iso(m, ax) : D_aniso(m, ax, ay);
}

/* Smith's Lambda, signed: negative for downward w (Lambda(-w) = -1 -
 * Lambda(w)); Cycles' thresholds at |w.z| = 0.9999. */
static float mf_lambda(sp__v3 w, float ax, float ay)
{
    if (w.z > 0.9999f)
        return 0.0f;
    if (w.z < -0.9999f)
        return -0.9999f;
    float inv_z2 = 1.0f / sp__fmaxf(w.z * w.z, 1e-7f);
    float x = w.x * ax, y = w.y * ay;
    float s = sqrtf(1.0f + (x * x + y * y) * inv_z2);
    if (w.z <= 0.0f)
        s = -s;
    return 0.5f * (s - 1.0f);
}

/* Height distribution: uniform on [-1, 1]. */
static float C1_of(float h) { return sat(0.5f * (h + 1.0f)); }
static float invC1_of(float c) { return 2.0f * sat(c) - 1.0f; }

/* Probability that a ray from a height with CDF value C1 leaves along w. */
static float G1_of(sp__v3 w, float C1, float lambda)
{
    if (w.z > 0.9999f)
        return 1.0f;
    if (w.z < 1e-5f)
        return 0.0f;
    return powf(C1, lambda);
}

/* The next height along w from the current one; 0 when the walk leaves the
 * surface.  As Cycles: an upward ray that does not leave is put at the top
 * (C1 = 1), where the paper samples the height between. */
static int next_height(sp__v3 w, float *h, float *C1, float *G1, float lambda, float u)
{
    if (w.z > 0.9999f)
        return 0;
    if (w.z < -0.9999f) {
        *C1 *= u;
        *h = invC1_of(*C1);
        *G1 = G1_of(w, *C1, lambda);
    } else if (fabsf(w.z) >= 1e-4f) {
        if (u > 1.0f - *G1)
            return 0;
        if (lambda >= 0.0f)
            *C1 = 1.0f;
        else
            *C1 *= powf(1.0f - u, -1.0f / lambda);
        *h = invC1_of(*C1);
        *G1 = G1_of(w, *C1, lambda);
    }
    return 1;
}

/* Slopes of the visible normals of the unit-roughness GGX seen at
 * cos_theta (Heitz and d'Eon 2014, the supplemental's P22 sampling with
 * Cycles' guards). */
static void sample_slopes11(float cos_i, float ux, float uy, float *sx, float *sy)
{
    if (cos_i > 0.9999f || fabsf(cos_i) < 1e-6f) {
        float r = sqrtf(ux / sp__fmaxf(1.0f - ux, 1e-7f));
        float phi = 2.0f * SP__PI * uy;
        *sx = r * cosf(phi);
        *sy = r * sinf(phi);
        return;
    }
    float sin_i = safe_sqrt(1.0f - cos_i * cos_i);
    float tan_i = sin_i / cos_i;
    float proj = 0.5f * (cos_i + 1.0f);
    *sx = *sy = 0.0f;
    if (proj < 1e-4f)
        return;
    float A = 2.0f * ux * proj / cos_i - 1.0f;
    float q = A * A - 1.0f;
    if (fabsf(q) < 1e-7f)
        return;
    q = 1.0f / q;
    float disc = safe_sqrt(tan_i * tan_i * q * q - (A * A - tan_i * tan_i) * q);
    float x_hi = tan_i * q + disc;
    float x = (A < 0.0f || x_hi > 1.0f / tan_i) ? tan_i * q - disc : x_hi;
    float s = uy >= 0.5f ? 2.0f * (uy - 0.5f) : 2.0f * (0.5f - uy);
    float z = (s * (s * (s * 0.27385f - 0.73369f) + 0.46341f)) /
              (s * (s * (s * 0.093073f + 0.309420f) - 1.0f) + 0.597999f);
    float y = z * sqrtf(1.0f + x * x);
    *sx = x;
    *sy = uy >= 0.5f ? y : -y;
}

/* A visible normal for the view w (w.z may be negative: the walk can see
 * the microsurface from below its mean plane). */
static sp__v3 sample_vndf(sp__v3 w, float ax, float ay, float ux, float uy)
{
    sp__v3 ws = sp__v3_normalize(sp__v3_make(ax * w.x, ay * w.y, w.z));
    float sx, sy;
    sample_slopes11(ws.z, ux, uy, &sx, &sy);
    float pl = sqrtf(ws.x * ws.x + ws.y * ws.y);
    float c = 0.0f, s = 0.0f;
    if (pl > 0.0f) {
        c = ws.x / pl;
        s = ws.y / pl;
    }
    float slope_x = ax * (c * sx - s * sy);
    float slope_y = ay * (s * sx + c * sy);
    return sp__v3_normalize(sp__v3_make(-slope_x, -slope_y, 1.0f));
}

/* --- phase functions ---------------------------------------------------------------- */

/* Density (per solid angle of l) of scattering towards l for a walk
 * travelling along w (a conductor microfacet). */
static float phase_glossy(sp__v3 w, float lambda, sp__v3 l, float ax, float ay)
{
    if (w.z > 0.9999f)
        return 0.0f;
    sp__v3 h = sp__v3_normalize(sp__v3_sub(l, w));
    if (h.z < 0.0f)
        return 0.0f;
    float area = w.z < -0.9999f ? 1.0f : lambda * w.z;
    float c = -sp__v3_dot(w, h);
    if (c < 0.0f)
        return 0.0f;
    return sp__fmaxf(0.0f, c) * 0.25f / sp__fmaxf(area * c, 1e-7f) * D_of(h, ax, ay);
}

/* The same for a dielectric: reflection with F, refraction with 1 - F.
 * l_outside: l on the walk's side.  Isotropic (Cycles: D_ggx of alpha). */
static float phase_glass(sp__v3 w, float lambda, sp__v3 l, int l_outside, float a, float eta)
{
    if (w.z > 0.9999f)
        return 0.0f;
    float area = w.z < -0.9999f ? 1.0f : lambda * w.z;
    if (l_outside) {
        sp__v3 h = sp__v3_normalize(sp__v3_sub(l, w));
        if (h.z < 0.0f)
            return 0.0f;
        float c = -sp__v3_dot(w, h);
        return sp__fresnel_dielectric(c, eta) * sp__fmaxf(0.0f, c) * D_iso(h, a) * 0.25f /
               (area * c);
    }
    sp__v3 h = sp__v3_normalize(sp__v3_sub(sp__v3_scale(l, eta), w));
    if (h.z < 0.0f)
        h = sp__v3_neg(h);
    float cw = -sp__v3_dot(w, h), cl = sp__v3_dot(l, h);
    if (cw < 0.0f)
        return 0.0f;
    float t = cw + eta * cl;
    return (1.0f - sp__fresnel_dielectric(cw, eta)) * sp__fmaxf(0.0f, cw) * sp__fmaxf(0.0f, -cl) *
           D_iso(h, a) / (area * t * t);
}

/* Scatter off the dielectric microfacet m: wi points away from it (-wr);
 * reflection with probability F.  *reflected tells which. */
static sp__v3 scatter_glass(sp__v3 wi, float eta, sp__v3 m, float u, int *reflected)
{
    float c = sp__v3_dot(wi, m);
    float F = sp__fresnel_dielectric(c, eta);
    if (u < F) {
        *reflected = 1;
        return sp__v3_sub(sp__v3_scale(m, 2.0f * c), wi);
    }
    *reflected = 0;
    float ie = 1.0f / eta;
    float ct = -safe_sqrt(1.0f - (1.0f - c * c) * ie * ie);
    return sp__v3_normalize(sp__v3_sub(sp__v3_scale(m, c * ie + ct), sp__v3_scale(wi, ie)));
}

/* Cycles interpolate_fresnel_color (no clamp). */
static sp__v3 fresnel_color(sp__v3 L, sp__v3 H, float eta, float F0, sp__v3 cspec0)
{
    float FH = (sp__fresnel_dielectric(sp__v3_dot(L, H), eta) - F0) / (1.0f - F0);
    return sp__v3_add(sp__v3_scale(cspec0, 1.0f - FH), splat3(FH));
}

static float beta_fn(float x, float y) { return expf(lgammaf(x) + lgammaf(y) - lgammaf(x + y)); }

/* --- the walks (Cycles mf_eval / mf_sample) ----------------------------------------------- */

/* f |l.z| estimated; glass selects the dielectric phase function.
 * fresnel: the Fresnel colours apply (cspec0; eta for the conductor). */
static sp__v3 walk_eval(int glass, sp__v3 v, sp__v3 l, int l_outside, sp__v3 color, float ax,
                        float ay, float eta, int fresnel, sp__v3 cspec0, sp__mf_rng *rng)
{
    sp__v3 zero = splat3(0.0f);
    /* evaluate from the shallower of the two directions (less noise;
     * reciprocity gives the same value up to the cosines) */
    int swapped = 0;
    if (glass && v.z * l.z < 0.0f) {
        if (-l.z < v.z) {
            swapped = 1;
            sp__v3 t = sp__v3_neg(l);
            l = sp__v3_neg(v);
            v = t;
        }
    } else if (l.z < v.z) {
        swapped = 1;
        sp__v3 t = l;
        l = v;
        v = t;
    }
    if (v.z < 1e-5f || (l_outside && l.z < 1e-5f) || (!l_outside && l.z > -1e-5f))
        return zero;

    float lambda_r = mf_lambda(sp__v3_neg(v), ax, ay);
    float shadow_lambda = mf_lambda(l_outside ? l : sp__v3_neg(l), ax, ay);

    /* single scattering, analytically */
    sp__v3 e;
    sp__v3 thr = splat3(1.0f);
    sp__v3 wh = sp__v3_normalize(sp__v3_add(v, l));
    if (glass) {
        float p = phase_glass(sp__v3_neg(v), lambda_r, l, l_outside, ax, eta);
        if (l_outside)
            p *= -lambda_r / (shadow_lambda - lambda_r);
        else
            p *= -lambda_r * beta_fn(-lambda_r, shadow_lambda + 1.0f);
        e = splat3(p);
    } else {
        float G2 = 1.0f / (1.0f - (lambda_r + 1.0f) + shadow_lambda);
        e = splat3(G2 * 0.25f / v.z * D_of(wh, ax, ay));
    }
    float F0 = sp__fresnel_dielectric(1.0f, eta);
    if (fresnel) {
        thr = fresnel_color(v, wh, eta, F0, cspec0);
        e = sp__v3_mul(e, thr);
    }

    /* the walk: after each bounce (from the second on), what leaves towards l */
    sp__v3 wr = sp__v3_neg(v);
    float hr = 1.0f, C1_r = 1.0f, G1_r = 0.0f;
    int outside = 1;
    for (int order = 0; order < MF_ORDERS; order++) {
        float u_h = sp__mf_rand(rng);
        if (!next_height(wr, &hr, &C1_r, &G1_r, lambda_r, u_h))
            break;
        float uy = sp__mf_rand(rng);
        float ux = sp__mf_rand(rng);
        sp__v3 wm = sample_vndf(sp__v3_neg(wr), ax, ay, ux, uy);
        float Gs = 0.0f;
        if (order > 0 || (glass && fresnel))
            Gs = G1_of(l_outside ? l : sp__v3_neg(l), C1_of(outside == l_outside ? hr : -hr),
                       shadow_lambda);
        if (glass && order == 0 && fresnel) {
            /* with Fresnel colours the single scattering is estimated too
             * (the analytic term has no colour) */
            float p = outside ? phase_glass(wr, lambda_r, l, l_outside, ax, eta)
                              : phase_glass(wr, lambda_r, sp__v3_neg(l), !l_outside, ax, 1.0f / eta);
            e = sp__v3_scale(thr, p * Gs);
        }
        if (order > 0) {
            if (glass) {
                float p = outside ? phase_glass(wr, lambda_r, l, l_outside, ax, eta)
                                  : phase_glass(wr, lambda_r, sp__v3_neg(l), !l_outside, ax,
                                                1.0f / eta);
                e = sp__v3_add(e, sp__v3_scale(thr, p * Gs));
            } else {
                /* Cycles multiplies the conductor's phase by the throughput
                 * and then by the throughput again (colour squared for the
                 * higher orders of eval; sample has it once): kept */
                float p = phase_glossy(wr, lambda_r, l, ax, ay);
                e = sp__v3_add(e, sp__v3_scale(sp__v3_mul(thr, thr), p * Gs));
            }
        }
        if (order + 1 < MF_ORDERS) {
            if (glass) {
                sp__v3 wprev = sp__v3_neg(wr);
                int refl;
                float u_p = sp__mf_rand(rng);
                wr = scatter_glass(wprev, outside ? eta : 1.0f / eta, wm, u_p, &refl);
                if (!refl) {
                    outside = !outside;
                    wr = sp__v3_neg(wr);
                    hr = -hr;
                }
                if (fresnel && !refl)
                    thr = sp__v3_mul(thr, color);
                else if (fresnel && order > 0)
                    thr = sp__v3_mul(thr, fresnel_color(wprev, wm, eta, F0, cspec0));
            } else {
                sp__v3 wprev = sp__v3_neg(wr);
                if (fresnel && order > 0)
                    thr = sp__v3_mul(thr, fresnel_color(wprev, wm, eta, F0, cspec0));
                wr = sp__v3_sub(sp__v3_scale(wm, 2.0f * sp__v3_dot(wprev, wm)), wprev);
            }
            lambda_r = mf_lambda(wr, ax, ay);
            if (!fresnel)
                thr = sp__v3_mul(thr, color);
            C1_r = C1_of(hr);
            G1_r = G1_of(wr, C1_r, lambda_r);
        }
    }
    if (swapped)
        e = sp__v3_scale(e, fabsf(v.z / l.z));
    return e;
}

/* The walk from v until it leaves; its throughput, the direction in *l
 * (0 and +z when it does not leave within MF_ORDERS bounces). */
static sp__v3 walk_sample(int glass, sp__v3 v, sp__v3 color, float ax, float ay, float eta,
                          int fresnel, sp__v3 cspec0, sp__mf_rng *rng, sp__v3 *l)
{
    sp__v3 thr = splat3(1.0f);
    sp__v3 wr = sp__v3_neg(v);
    float lambda_r = mf_lambda(wr, ax, ay);
    float hr = 1.0f, C1_r = 1.0f, G1_r = 0.0f;
    int outside = 1;
    float F0 = sp__fresnel_dielectric(1.0f, eta);
    for (int order = 0; order < MF_ORDERS; order++) {
        float u_h = sp__mf_rand(rng);
        if (!next_height(wr, &hr, &C1_r, &G1_r, lambda_r, u_h)) {
            *l = outside ? wr : sp__v3_neg(wr);
            return thr;
        }
        float uy = sp__mf_rand(rng);
        float ux = sp__mf_rand(rng);
        sp__v3 wm = sample_vndf(sp__v3_neg(wr), ax, ay, ux, uy);
        /* the first bounce's colour is the closure weight */
        if (!fresnel && order > 0)
            thr = sp__v3_mul(thr, color);
        sp__v3 wprev = sp__v3_neg(wr);
        if (glass) {
            int refl;
            float u_p = sp__mf_rand(rng);
            wr = scatter_glass(wprev, outside ? eta : 1.0f / eta, wm, u_p, &refl);
            if (!refl) {
                hr = -hr;
                wr = sp__v3_neg(wr);
                outside = !outside;
            }
            if (fresnel) {
                if (!refl) {
                    thr = sp__v3_mul(thr, color);
                } else {
                    sp__v3 t = fresnel_color(wprev, wm, eta, F0, cspec0);
                    thr = order == 0 ? t : sp__v3_mul(thr, t);
                }
            }
        } else {
            if (fresnel) {
                sp__v3 t = fresnel_color(wprev, wm, eta, F0, cspec0);
                thr = order == 0 ? t : sp__v3_mul(thr, t);
            }
            wr = sp__v3_sub(sp__v3_scale(wm, 2.0f * sp__v3_dot(wprev, wm)), wprev);
        }
        /* as Cycles: C1_r is not recomputed after a refraction flips hr */
        lambda_r = mf_lambda(wr, ax, ay);
        G1_r = G1_of(wr, C1_r, lambda_r);
    }
    *l = sp__v3_make(0.0f, 0.0f, 1.0f);
    return splat3(0.0f);
}

/* --- the closures ------------------------------------------------------------------------ */

sp__v3 sp__mf_glossy_eval(sp__v3 v, sp__v3 l, float ax, float ay, sp__v3 color,
                          const sp__mf_fresnel *fr, sp__mf_rng *rng)
{
    if (fr)
        return walk_eval(0, v, l, 1, color, ax, ay, fr->eta, 1, fr->cspec0, rng);
    return walk_eval(0, v, l, 1, color, ax, ay, 1.0f, 0, splat3(0.0f), rng);
}

sp__v3 sp__mf_glossy_sample(sp__v3 v, float ax, float ay, sp__v3 color, const sp__mf_fresnel *fr,
                            sp__mf_rng *rng, sp__v3 *l)
{
    if (fr)
        return walk_sample(0, v, color, ax, ay, fr->eta, 1, fr->cspec0, rng, l);
    return walk_sample(0, v, color, ax, ay, 1.0f, 0, splat3(0.0f), rng, l);
}

sp__v3 sp__mf_glass_eval(sp__v3 v, sp__v3 l, float alpha, float eta, sp__v3 color,
                         const sp__mf_fresnel *fr, sp__mf_rng *rng)
{
    int transmit = l.z < 0.0f;
    /* Cycles: the Fresnel colours only for reflection; a transmission is
     * evaluated with the plain colour per bounce */
    int fresnel = fr != NULL && !transmit;
    return walk_eval(1, v, l, !transmit, color, alpha, alpha, eta, fresnel,
                     fresnel ? fr->cspec0 : color, rng);
}

sp__v3 sp__mf_glass_sample(sp__v3 v, float alpha, float eta, sp__v3 color,
                           const sp__mf_fresnel *fr, sp__mf_rng *rng, sp__v3 *l)
{
    return walk_sample(1, v, color, alpha, alpha, eta, fr != NULL, fr ? fr->cspec0 : splat3(0.0f),
                       rng, l);
}

/* --- the pdfs -------------------------------------------------------------------------------- */

float sp__mf_ggx_albedo(float r)
{
    float a = 0.806495f * expf(-1.98712f * r * r) + 0.199531f;
    a -= ((((((1.76741f * r - 8.43891f) * r + 15.784f) * r - 14.398f) * r + 6.45221f) * r -
           1.19722f) * r + 0.027803f) * r + 0.00568739f;
    return sat(a);
}

float sp__mf_ggx_transmission_albedo(float a, float ior)
{
    if (ior < 1.0f)
        ior = 1.0f / ior;
    a = sat(a);
    ior = ior < 1.0f ? 1.0f : ior > 3.0f ? 3.0f : ior;
    float I1 = 0.0476898f * expf(-0.978352f * (ior - 0.65657f) * (ior - 0.65657f)) -
               0.033756f * ior + 0.993261f;
    float R1 = (((0.116991f * a - 0.270369f) * a + 0.0501366f) * a - 0.00411511f) * a + 1.00008f;
    float I2 = (((-2.08704f * ior + 26.3298f) * ior - 127.906f) * ior + 292.958f) * ior - 287.946f +
               199.803f / (ior * ior) - 101.668f / (ior * ior * ior);
    float R2 = ((((5.3725f * a - 24.9307f) * a + 22.7437f) * a - 3.40751f) * a + 0.0986325f) * a +
               0.00493504f;
    return sat(1.0f + I2 * R2 * 0.0019127f - (1.0f - I1) * (1.0f - R1) * 9.3205f);
}

float sp__mf_glossy_pdf(sp__v3 v, sp__v3 l, float ax, float ay)
{
    float D = D_of(sp__v3_normalize(sp__v3_add(v, l)), ax, ay);
    float lambda = mf_lambda(v, ax, ay);
    float single = 0.25f * D / sp__fmaxf((1.0f + lambda) * v.z, 1e-7f);
    float multi = l.z * SP__INV_PI;
    float albedo = sp__mf_ggx_albedo(ax == ay ? ax : sqrtf(ax * ay));
    return albedo * single + (1.0f - albedo) * multi;
}

float sp__mf_glass_pdf(sp__v3 v, sp__v3 l, float alpha, float eta)
{
    int reflect = v.z * l.z > 0.0f;
    sp__v3 h = sp__v3_add(v, reflect ? l : sp__v3_scale(l, eta));
    float hl = sp__v3_length(h);
    h = hl > 0.0f ? sp__v3_scale(h, 1.0f / hl) : h;
    if (h.z < 0.0f)
        h = sp__v3_neg(h);
    sp__v3 rv = v.z < 0.0f ? sp__v3_neg(v) : v;
    float lambda = mf_lambda(rv, alpha, alpha);
    float D = D_iso(h, alpha);
    float F = sp__fresnel_dielectric(sp__v3_dot(rv, h), eta);
    float multi = fabsf(l.z * SP__INV_PI);
    if (reflect) {
        float single = 0.25f * D / sp__fmaxf((1.0f + lambda) * rv.z, 1e-7f);
        float albedo = sp__mf_ggx_albedo(alpha);
        return F * (albedo * single + (1.0f - albedo) * multi);
    }
    float single = fabsf(sp__v3_dot(rv, h) * sp__v3_dot(l, h) * D * eta * eta /
                         sp__fmaxf((1.0f + lambda) * rv.z * hl * hl, 1e-7f));
    float albedo = sp__mf_ggx_transmission_albedo(alpha, eta);
    return (1.0f - F) * (albedo * single + (1.0f - albedo) * multi);
}
