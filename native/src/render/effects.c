/*
 * effects.c - procedural surface effects: evaluation
 * (effects.h, docs/effects.md).
 */
#include "render/effects.h"
#include "base/internal.h"

#include <math.h>
#include <string.h>

#include "render/noise.h"

/* --- evaluation (docs/effects.md) ------------------------------------------ */

static inline float clamp01(float x) { return x < 0 ? 0.0f : x > 1 ? 1.0f : x; }
static inline float lerpf(float a, float b, float t) { return a + t * (b - a); }
static inline float smooth(float e0, float e1, float x)
{
    float t = clamp01((x - e0) / (e1 - e0));
    return t * t * (3.0f - 2.0f * t);
}

float sp__effect_height(float z, float zmin, float zmax)
{
    if (!(zmax > zmin) || !isfinite(z))
        return 0.0f;
    return clamp01((z - zmin) / (zmax - zmin));
}

/* Salted seeds: the same seed gives unrelated patterns for different
 * effects and for the different noises of one effect. */
static inline uint32_t salt(const sp__effect_params *e, uint32_t k)
{
    return sp__noise_hash3((int32_t)e->type, (int32_t)k, 0x51ed, e->seed);
}

/* The extent band: 1 inside [lo, hi], 0 outside, with a feather of 10% of
 * the band inside each edge that is not the object's own end (0 or 1). */
static float band_gate(const sp__effect_params *e, float h, float *inside)
{
    float lo = e->extent[0], hi = e->extent[1];
    *inside = 0;
    if (!(hi > lo) || h < lo || h > hi)
        return 0.0f;
    float f = 0.1f * (hi - lo), g = 1.0f;
    if (lo > 0)
        g *= smooth(lo, lo + f, h);
    if (hi < 1)
        g *= 1.0f - smooth(hi - f, hi, h);
    *inside = (h - lo) / (hi - lo);
    return g;
}

/* Coverage of a pattern value v in [0,1] for an amount: a threshold that
 * falls from above 1 (amount 0: nothing) to below 0 (amount 1: all), with a
 * transition of half-width w set by the contrast.  Nondecreasing in amount
 * for every v. */
static float cover(float v, float amount, float contrast)
{
    float w = 0.02f + 0.25f * (1.0f - clamp01(contrast));
    float t = (1.0f + w) - clamp01(amount) * (1.0f + 2.0f * w);
    return smooth(t - w, t + w, clamp01(v));
}

static const sp__noise_fbm_params fbm5 = {5, 2.0f, 0.5f};
static const sp__noise_fbm_params fbm3 = {3, 2.0f, 0.5f};

/* tanh by its (3,2) Pade approximant, exact at 0 and reaching 1 at |y| = 3
 * with zero slope; monotone.  Only + * / : the same result everywhere. */
static inline float tanh_pade(float y)
{
    y = y < -3.0f ? -3.0f : y > 3.0f ? 3.0f : y;
    return y * (27.0f + y * y) / (27.0f + 9.0f * y * y);
}

/* fBm made roughly uniform on [0,1]: the 5-octave fBm is near-normal with
 * standard deviation 0.155 (measured: tests/test_noise.c), mapped through
 * the normal CDF (Page's tanh form), so that a coverage threshold moving
 * linearly with the amount covers a share of the surface close to it. */
static inline float fbm01(sp__v3 q, uint32_t seed, const sp__noise_fbm_params *p)
{
    float x = sp__noise_fbm(q.x, q.y, q.z, seed, p) * (1.0f / 0.155f);
    return clamp01(0.5f + 0.5f * tanh_pade(0.7978846f * (x + 0.044715f * x * x * x)));
}

typedef struct eval {
    float mask;
    sp__v3 color;      /* the deposit's color at the point */
    sp__v3 tilt;       /* world-space normal offset at full mask (scratches, icing) */
} eval;

static sp__v3 noise_point(const sp__effect_params *e, const sp__effect_hit *h)
{
    float s = e->scale > 0 ? 1.0f / e->scale : 1.0f;
    sp__v3 p = e->space == SP__EFFECT_SPACE_WORLD ? h->p_world : h->p_object;
    return sp__v3_scale(p, s);
}

static float height_of(const sp__effect_params *e, const sp__effect_hit *h)
{
    return e->space == SP__EFFECT_SPACE_WORLD ? h->height_world : h->height_object;
}

static sp__v3 varied(const sp__effect_params *e, float a, float b)
{
    /* a, b clamped to [-1,1]: brightness and hue (green against red) */
    a = a < -1.0f ? -1.0f : a > 1.0f ? 1.0f : a;
    b = b < -1.0f ? -1.0f : b > 1.0f ? 1.0f : b;
    float cv = clamp01(e->color_variation);
    float k = fmaxf(0.0f, 1.0f + 0.6f * cv * a);
    float g = fmaxf(0.0f, 1.0f + 0.4f * cv * b);
    return sp__v3_make(fmaxf(0.0f, e->color[0]) * k, fmaxf(0.0f, e->color[1]) * k * g,
                       fmaxf(0.0f, e->color[2]) * k);
}

static void eval_dirt(const sp__effect_params *e, const sp__effect_hit *h, int full, eval *out)
{
    float inside, gate = band_gate(e, height_of(e, h), &inside);
    if (gate <= 0)
        return;
    sp__v3 q = noise_point(e, h);
    float n = fbm01(q, salt(e, 0), &fbm5);
    float low = 1.0f - inside;
    float side = 1.0f - fmaxf(0.0f, h->ns_world.z);   /* 0 facing up, 1 sideways or down */
    float v = 0.5f * n + 0.3f * low + 0.2f * side;
    out->mask = gate * cover(v, e->amount, e->contrast);
    if (full && out->mask > 0) {
        float a = sp__noise_fbm(2 * q.x, 2 * q.y, 2 * q.z, salt(e, 1), &fbm3);
        out->color = varied(e, 1.5f * a, 1.5f * n - 0.75f);
    }
}

static void eval_rust(const sp__effect_params *e, const sp__effect_hit *h,
                      const sp__bsdf_params *bp, int full, eval *out)
{
    float inside, gate = band_gate(e, height_of(e, h), &inside);
    gate *= 0.25f + 0.75f * clamp01(bp->metallic);
    if (gate <= 0)
        return;
    sp__v3 q = noise_point(e, h);
    float f1;
    uint32_t id;
    sp__noise_worley(q.x, q.y, q.z, salt(e, 0), &f1, NULL, &id);
    float radius = 0.35f + 0.5f * (float)(id >> 8) * (1.0f / 16777216.0f);
    float spot = clamp01(1.0f - f1 / (1.4f * radius));
    float n = fbm01(sp__v3_scale(q, 2.0f), salt(e, 1), &fbm5);
    float v = 0.55f * spot + 0.45f * n;
    out->mask = gate * cover(v, e->amount, e->contrast);
    if (full && out->mask > 0) {
        float a = (float)(id & 0xffu) * (2.0f / 255.0f) - 1.0f;
        float b = (float)((id >> 8) & 0xffu) * (2.0f / 255.0f) - 1.0f;
        out->color = varied(e, 0.6f * a + 0.8f * (n - 0.5f), b);
    }
}

/* Scratches: straight segments in the plane of each object axis
 * (triplanar, weighted by the object-space normal), one candidate segment
 * per cell of a grid of 2 x 0.5 scale cells aligned with `angle`; a
 * segment exists when its cell's hash is below the amount, so the set of
 * segments only grows with the amount. */
static void eval_scratches(const sp__effect_params *e, const sp__effect_hit *h, int full,
                           eval *out)
{
    float inside, gate = band_gate(e, height_of(e, h), &inside);
    if (gate <= 0 || !(e->amount > 0))
        return;
    sp__v3 n = h->n_object;
    float an[3] = {fabsf(n.x), fabsf(n.y), fabsf(n.z)};
    float w[3], wsum = 0;
    for (int k = 0; k < 3; k++) {
        float t = fmaxf(an[k] - 0.3f, 0.0f);
        w[k] = t * t;
        wsum += w[k];
    }
    if (!(wsum > 0))
        return;
    float inv_scale = e->scale > 0 ? 1.0f / e->scale : 1.0f;
    sp__v3 p = sp__v3_scale(e->space == SP__EFFECT_SPACE_WORLD ? h->p_world : h->p_object,
                            inv_scale);
    /* the main direction through double precision libm (rounded to float:
     * the same on every libm in practice); the per-scratch jitter by series */
    double ang_d = (double)e->angle * (SP__PI_D / 180.0);
    float ca = (float)cos(ang_d), sa = (float)sin(ang_d);
    const float L = 2.0f, H = 0.5f;
    const uint32_t s0 = salt(e, 0), s1 = salt(e, 1), s2 = salt(e, 2);
    float mask = 0;
    sp__v3 tilt = sp__v3_make(0, 0, 0);
    for (int k = 0; k < 3; k++) {
        if (w[k] <= 0)
            continue;
        /* plane axes: normal z -> (x, y); y -> (x, z); x -> (y, z) */
        float a = k == 0 ? p.y : p.x, b = k == 2 ? p.y : p.z;
        float s = a * ca + b * sa, t = -a * sa + b * ca;
        float fs = floorf(s / L), ft = floorf(t / H);
        if (!(fabsf(fs) < 1e9f && fabsf(ft) < 1e9f))
            continue;
        int32_t ci = (int32_t)fs, cj = (int32_t)ft;
        float best = 0, best_across = 0, best_cos = 1, best_sin = 0;
        for (int di = -1; di <= 1; di++)
            for (int dj = -1; dj <= 1; dj++) {
                uint32_t hh = sp__noise_hash3(ci + di, cj + dj, k, s0);
                float present = (float)(hh >> 8) * (1.0f / 16777216.0f);
                if (!(present < e->amount))
                    continue;
                uint32_t h2 = sp__noise_hash3(ci + di, cj + dj, k, s1);
                uint32_t h3 = sp__noise_hash3(ci + di, cj + dj, k, s2);
                float u1 = (float)(h2 >> 24) * (1.0f / 256.0f);
                float u2 = (float)((h2 >> 16) & 0xffu) * (1.0f / 256.0f);
                float u3 = (float)((h2 >> 8) & 0xffu) * (1.0f / 256.0f);
                float u4 = (float)(h2 & 0xffu) * (1.0f / 256.0f);
                float u5 = (float)(h3 >> 24) * (1.0f / 256.0f);
                float u6 = (float)((h3 >> 16) & 0xffu) * (1.0f / 256.0f);
                float ds = s - ((float)(ci + di) + u1) * L;
                float dt = t - ((float)(cj + dj) + u2) * H;
                float half = 0.5f + u3;                  /* length 1..3 scale */
                float jit = (u4 - 0.5f) * 0.35f;         /* +-10 degrees */
                float j2 = jit * jit;
                float cj_ = 1.0f - j2 * (0.5f - j2 * (1.0f / 24.0f));
                float sj = jit * (1.0f - j2 * ((1.0f / 6.0f) - j2 * (1.0f / 120.0f)));
                float along = ds * cj_ + dt * sj, across = -ds * sj + dt * cj_;
                float width = 0.02f + 0.03f * u6;        /* scale units */
                float m = (1.0f - smooth(0.0f, width, fabsf(across))) *
                          (1.0f - smooth(0.6f * half, half, fabsf(along))) * (0.5f + 0.5f * u5);
                if (m > best) {
                    best = m;
                    best_across = across;
                    best_cos = ca * cj_ - sa * sj;   /* cos, sin of angle + jitter */
                    best_sin = sa * cj_ + ca * sj;
                }
            }
        if (best <= 0)
            continue;
        float wk = w[k] / wsum;
        mask += wk * best;
        if (full) {
            /* V groove: the walls face the scratch's centre line */
            float ax = -best_sin, ay = best_cos;   /* across, in (a, b) */
            sp__v3 dir = k == 2 ? sp__v3_make(ax, ay, 0)
                         : k == 1 ? sp__v3_make(ax, 0, ay)
                                  : sp__v3_make(0, ax, ay);
            sp__v3 dw = e->space == SP__EFFECT_SPACE_WORLD ? dir
                                                           : sp__xform_vector(h->to_world, dir);
            float sign = best_across > 0 ? -1.0f : 1.0f;
            tilt = sp__v3_add(tilt, sp__v3_scale(sp__v3_normalize(dw), wk * sign * best));
        }
    }
    out->mask = clamp01(gate * mask);
    if (full && out->mask > 0) {
        out->color = varied(e, 0, 0);
        out->tilt = sp__v3_scale(tilt, gate * 0.6f * clamp01(e->contrast) / fmaxf(out->mask, 1e-6f));
    }
}

static const sp__noise_fbm_params fbm2 = {2, 2.0f, 0.5f};

static float fbm_at(sp__v3 q, uint32_t seed)
{
    return sp__noise_fbm(q.x, q.y, q.z, seed, &fbm2);
}

static void eval_icing(const sp__effect_params *e, const sp__effect_hit *h, int full, eval *out)
{
    float inside, gate = band_gate(e, height_of(e, h), &inside);
    float nz = h->ns_world.z;
    gate *= smooth(-0.3f, 0.2f, nz);
    if (gate <= 0)
        return;
    sp__v3 q = noise_point(e, h);
    float n = fbm01(q, salt(e, 0), &fbm5);
    float v = 0.5f * n + 0.5f * clamp01(0.5f + 0.5f * nz);
    out->mask = gate * cover(v, e->amount, e->contrast);
    if (full && out->mask > 0) {
        float a = sp__noise_fbm(2 * q.x, 2 * q.y, 2 * q.z, salt(e, 1), &fbm3);
        out->color = varied(e, 0.5f * a, 0);
        /* bumps: the gradient of a 2-octave fBm at 3x the frequency, by
         * forward differences, as a height field along the normal */
        const float d = 0.02f;
        sp__v3 q3 = sp__v3_scale(q, 3.0f);
        uint32_t sb = salt(e, 2);
        float f0 = fbm_at(q3, sb);
        sp__v3 g = sp__v3_make((fbm_at(sp__v3_add(q3, sp__v3_make(d, 0, 0)), sb) - f0) / d,
                               (fbm_at(sp__v3_add(q3, sp__v3_make(0, d, 0)), sb) - f0) / d,
                               (fbm_at(sp__v3_add(q3, sp__v3_make(0, 0, d)), sb) - f0) / d);
        /* a gradient in the noise's space is a covector: to world by the
         * inverse transpose */
        if (e->space != SP__EFFECT_SPACE_WORLD)
            g = sp__xform_normal(h->to_object, g);
        float k = 0.1f * clamp01(e->contrast);
        out->tilt = sp__v3_scale(g, -k);
    }
}

static void evaluate(const sp__effect_params *e, const sp__effect_hit *h,
                     const sp__bsdf_params *bp, int full, eval *out)
{
    out->mask = 0;
    out->color = sp__v3_make(0, 0, 0);
    out->tilt = sp__v3_make(0, 0, 0);
    if (!(e->amount > 0))
        return;
    switch (e->type) {
    case SP__EFFECT_DIRT: eval_dirt(e, h, full, out); break;
    case SP__EFFECT_RUST: eval_rust(e, h, bp, full, out); break;
    case SP__EFFECT_SCRATCHES: eval_scratches(e, h, full, out); break;
    case SP__EFFECT_ICING: eval_icing(e, h, full, out); break;
    default: break;
    }
    if (!(out->mask > 0))
        out->mask = 0;
}

float sp__effect_mask(const sp__effect_params *e, const sp__effect_hit *h,
                      const sp__bsdf_params *bp)
{
    eval ev;
    evaluate(e, h, bp, 0, &ev);
    return ev.mask;
}

/* Per type: the deposit's roughness (a lower bound blended in), metallic,
 * specular; transmission always goes to 0 (deposits are opaque) except
 * under scratches. */
float sp__effect_apply(const sp__effect_params *e, const sp__effect_hit *h,
                       sp__bsdf_params *bp, sp__v3 *ns, int *normal_changed)
{
    eval ev;
    evaluate(e, h, bp, 1, &ev);
    float m = ev.mask;
    if (m <= 0)
        return 0.0f;
    static const struct { float rough_min, rough, metallic, specular; } deposit[SP__EFFECT_COUNT] = {
        {0.85f, 0.90f, 0.0f, 0.25f},   /* dirt */
        {0.80f, 0.90f, 0.0f, 0.30f},   /* rust */
        {0.30f, 0.40f, 1.0f, 0.50f},   /* scratches: exposed metal, brushed */
        {0.20f, 0.35f, 0.0f, 0.50f},   /* icing */
    };
    int t = (unsigned)e->type < SP__EFFECT_COUNT ? (int)e->type : 0;
    bp->base_color = sp__v3_lerp(bp->base_color, ev.color, m);
    float r = e->type == SP__EFFECT_ICING ? deposit[t].rough
                                          : fmaxf(bp->roughness, deposit[t].rough_min);
    bp->roughness = lerpf(bp->roughness, r, m);
    bp->metallic = lerpf(bp->metallic, deposit[t].metallic, m);
    bp->specular = lerpf(bp->specular, deposit[t].specular, m);
    if (e->type != SP__EFFECT_SCRATCHES)
        bp->transmission = lerpf(bp->transmission, 0.0f, m);
    if (ns && (ev.tilt.x != 0 || ev.tilt.y != 0 || ev.tilt.z != 0)) {
        sp__v3 n0 = *ns;
        sp__v3 tan = sp__v3_sub(ev.tilt, sp__v3_scale(n0, sp__v3_dot(ev.tilt, n0)));
        sp__v3 n1 = sp__v3_normalize(sp__v3_add(n0, sp__v3_scale(tan, m)));
        if (sp__v3_length(n1) > 0.5f && isfinite(n1.x) && isfinite(n1.y) && isfinite(n1.z)) {
            *ns = n1;
            if (normal_changed)
                *normal_changed = 1;
        }
    }
    return m;
}

float sp__effects_apply(const sp__effect_params *effects, size_t count, const sp__effect_hit *h,
                        sp__bsdf_params *bp, sp__v3 *ns, int *normal_changed)
{
    float keep = 1.0f;
    for (size_t i = 0; i < count; i++)
        keep *= 1.0f - sp__effect_apply(&effects[i], h, bp, ns, normal_changed);
    return 1.0f - keep;
}
