/* test_bsdf.c - the Principled BSDF of the renderer (native/src/render/bsdf.h,
 * docs/bsdf.md).
 *
 * Random numbers come from the project's sequences (fixed seeds), so every
 * run is the same.  Monte Carlo estimates use Owen-scrambled Sobol points;
 * the chi-square test uses the pseudo-random sequence. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/bsdf.h"
#include "synthpipe/sequence.h"

#define PI_D 3.14159265358979323846

/* ------------------------------------------------------------------ */
/* Helpers                                                            */

static sp__v3 v3(float x, float y, float z) { return sp__v3_make(x, y, z); }

static int finite3(sp__v3 v) { return isfinite(v.x) && isfinite(v.y) && isfinite(v.z); }

/* A direction with cos theta = cz, azimuth phi. */
static sp__v3 dir_cos(float cz, float phi)
{
    float s = sqrtf(fmaxf(0.0f, 1.0f - cz * cz));
    return v3(s * cosf(phi), s * sinf(phi), cz);
}

/* Uniform direction on the sphere from (u1, u2). */
static sp__v3 sphere_dir(double u1, double u2)
{
    double z = 1.0 - 2.0 * u1, r = sqrt(fmax(0.0, 1.0 - z * z)), ph = 2.0 * PI_D * u2;
    return v3((float)(r * cos(ph)), (float)(r * sin(ph)), (float)z);
}

static sp_sequence *seq_new(sp_sequence_kind kind, uint32_t dims, uint64_t seed)
{
    sp_sequence *s = NULL;
    assert_int_equal(sp_sequence_new(kind, dims, seed, &s), SP_OK);
    return s;
}

static void seq_next3(sp_sequence *s, float u[3], double d[3])
{
    assert_int_equal(sp_sequence_next(s, d), SP_OK);
    for (int i = 0; i < 3; i++) {
        u[i] = (float)d[i];
        if (u[i] >= 1.0f)
            u[i] = 0x1.fffffep-1f; /* float rounding of 1 - 2^-32 */
    }
}

typedef struct tcase {
    const char *name;
    sp__bsdf_params p;
    int rough;      /* every microfacet lobe has roughness >= 0.3 (pdf tests) */
} tcase;

#define P(r, g, b, met, rough, spec, ior, tr) {{r, g, b}, met, rough, spec, ior, tr}

static const tcase cases[] = {
    {"diffuse gray r0.5", P(0.5f, 0.5f, 0.5f, 0, 0.5f, 0, 1.45f, 0), 1},
    {"diffuse white r1", P(1, 1, 1, 0, 1, 0, 1.45f, 0), 1},
    {"diffuse white r0", P(1, 1, 1, 0, 0, 0, 1.45f, 0), 1},
    {"plastic r0.4", P(0.8f, 0.2f, 0.1f, 0, 0.4f, 0.5f, 1.45f, 0), 1},
    {"smooth plastic", P(0.5f, 0.5f, 0.5f, 0, 0, 0.5f, 1.45f, 0), 0},
    {"coat over black r0.3", P(0, 0, 0, 0, 0.3f, 1.0f, 1.45f, 0), 1},
    {"gold r0.3", P(1.0f, 0.78f, 0.34f, 1, 0.3f, 0.5f, 1.45f, 0), 1},
    {"white metal r0.8", P(1, 1, 1, 1, 0.8f, 0.5f, 1.45f, 0), 1},
    {"white metal r0", P(1, 1, 1, 1, 0, 0.5f, 1.45f, 0), 0},
    {"black metal r0.5", P(0, 0, 0, 1, 0.5f, 0.5f, 1.45f, 0), 1},
    {"half metal r0.25", P(0.2f, 0.5f, 0.9f, 0.5f, 0.25f, 0.5f, 1.45f, 0), 0},
    {"glass r0", P(1, 1, 1, 0, 0, 0.5f, 1.45f, 1), 0},
    {"glass r0.05", P(1, 1, 1, 0, 0.05f, 0.5f, 1.45f, 1), 0},
    {"glass r0.3 ior1.5", P(1, 1, 1, 0, 0.3f, 0.5f, 1.5f, 1), 1},
    {"tinted glass r0.7", P(0.9f, 0.8f, 0.7f, 0, 0.7f, 0.5f, 1.33f, 1), 1},
    {"glass ior1 r0.5", P(1, 1, 1, 0, 0.5f, 0.5f, 1.0f, 1), 0},
    {"mix t0.5 m0.2 r0.4", P(0.7f, 0.6f, 0.5f, 0.2f, 0.4f, 0.5f, 1.45f, 0.5f), 1},
};
#define NCASES (sizeof cases / sizeof cases[0])

/* View directions: cos theta (negative: from behind / inside). */
static const float view_cos[] = {1.0f, 0.8f, 0.5f, 0.2f, 0.05f, -0.9f, -0.5f, -0.2f};
#define NVIEWS (sizeof view_cos / sizeof view_cos[0])
static const float view_phi = 0.7f;

static int is_glass(const sp__bsdf_params *p) { return p->transmission > 0.0f && p->metallic < 1.0f; }

/* ------------------------------------------------------------------ */
/* Independent reference (double): Walter et al. 2007 microfacet model,
 * Fresnel equations, Burley diffuse with retro-reflection, and the
 * Principled v1 lobe weights written from the Cycles 3.4 node setup. */

static double ref_fresnel(double ci, double eta)
{
    ci = fabs(ci);
    double st2 = (1.0 - ci * ci) / (eta * eta);
    if (st2 >= 1.0)
        return 1.0;
    double ct = sqrt(1.0 - st2);
    double rs = (ci - eta * ct) / (ci + eta * ct);
    double rp = (eta * ci - ct) / (eta * ci + ct);
    return 0.5 * (rs * rs + rp * rp);
}

typedef struct dv { double x, y, z; } dv;
static dv dvm(sp__v3 a) { dv r = {a.x, a.y, a.z}; return r; }
static double ddot(dv a, dv b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static dv dnorm(dv a)
{
    double l = sqrt(ddot(a, a));
    dv r = {a.x / l, a.y / l, a.z / l};
    return r;
}

static double ref_D(double cos_m, double a2)
{
    double c2 = cos_m * cos_m, t2 = (1.0 - c2) / c2;
    return a2 / (PI_D * c2 * c2 * (a2 + t2) * (a2 + t2));
}
static double ref_lambda(double c, double a2)
{
    double t2 = (1.0 - c * c) / (c * c);
    return 0.5 * (-1.0 + sqrt(1.0 + a2 * t2));
}
static double ref_schlick(double u) { double m = 1.0 - u; return m * m * m * m * m; }

/* f(wo, wi) per channel (no cos), delta lobes excluded. */
static void ref_eval(const sp__bsdf_params *p, sp__v3 wo_f, sp__v3 wi_f, double out[3])
{
    dv wo = dvm(wo_f), wi = dvm(wi_f);
    double eta = p->ior;
    if (wo.z < 0) {
        wo.z = -wo.z;
        wi.z = -wi.z;
        eta = 1.0 / eta;
    }
    double base[3] = {p->base_color.x, p->base_color.y, p->base_color.z};
    double m = p->metallic, t = p->transmission, r = p->roughness, s = p->specular;
    double ft = t * (1 - m), ws = 1 - ft, a = r * r, a2 = a * a;
    int spec = ws > 1e-6 && (s > 1e-6 || m > 1e-6);
    int delta = a2 <= 1e-7;
    double Fm = ref_fresnel(wo.z, eta);
    for (int c = 0; c < 3; c++)
        out[c] = 0;
    if (wi.z > 0) {
        double FV = ref_schlick(wo.z), FL = ref_schlick(wi.z), RR = r * (1 + ddot(wo, wi));
        double fd = ((1 - 0.5 * FV) * (1 - 0.5 * FL) + RR * (FL + FV + FL * FV * (RR - 1))) / PI_D;
        for (int c = 0; c < 3; c++)
            out[c] += base[c] * (1 - m) * (1 - t) * fd;
        if (!delta) {
            dv h = dnorm((dv){wo.x + wi.x, wo.y + wi.y, wo.z + wi.z});
            double G = 1 / (1 + ref_lambda(wo.z, a2) + ref_lambda(wi.z, a2));
            double mf = ref_D(h.z, a2) * G / (4 * wo.z * wi.z);
            if (spec) {
                double x = sqrt(0.08 * s), es = (1 + x) / (1 - x), F0 = 0.08 * s;
                double FH = (ref_fresnel(ddot(wi, h), es) - F0) / (1 - F0);
                for (int c = 0; c < 3; c++) {
                    double c0 = fmin(1, fmax(0, 0.08 * s * (1 - m) + base[c] * m));
                    out[c] += ws * (c0 * (1 - FH) + FH) * mf;
                }
            }
            if (ft > 1e-6)
                for (int c = 0; c < 3; c++)
                    out[c] += ft * Fm * mf;
        }
    } else if (wi.z < 0 && ft > 1e-6 && !delta && fabs(eta - 1) >= 1e-4) {
        /* Walter eq. 21 with i = wo (eta_i = 1), o = wi (eta_o = eta), no (1 - F) */
        dv h = dnorm((dv){-(wo.x + eta * wi.x), -(wo.y + eta * wi.y), -(wo.z + eta * wi.z)});
        if (h.z < 0)
            h = (dv){-h.x, -h.y, -h.z};
        double ih = ddot(wo, h), oh = ddot(wi, h);
        if (ih > 0 && oh < 0) {
            double G = 1 / (1 + ref_lambda(wo.z, a2) + ref_lambda(-wi.z, a2));
            double den = ih + eta * oh;
            double f = fabs(ih) * fabs(oh) / (wo.z * fabs(wi.z)) * eta * eta * G * ref_D(h.z, a2) /
                       (den * den);
            for (int c = 0; c < 3; c++)
                out[c] += ft * base[c] * fmax(1e-4, 1 - Fm) * f;
        }
    }
}

/* The closed-form directional albedo of Cycles' principled diffuse (white,
 * weight 1) at cos theta_o = mo, roughness r: 1-D integrals in mu. */
static double ref_diffuse_albedo(double mo, double r)
{
    double FV = ref_schlick(mo), so2 = 1 - mo * mo;
    /* Simpson over mu in [0,1] of J1[g] = 2 (1 + mu mo) g mu and
     * J2[g] = 2 ((1 + mu mo)^2 + (1 - mu^2) so2 / 2) g mu, g in {1, F} */
    const int n = 4000;
    double j1_1 = 0, j1_F = 0, j2_F = 0, i_F = 0;
    for (int i = 0; i <= n; i++) {
        double mu = (double)i / n, w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
        double F = ref_schlick(mu), a = 1 + mu * mo;
        double b = a * a + 0.5 * (1 - mu * mu) * so2;
        j1_1 += w * 2 * a * mu;
        j1_F += w * 2 * a * F * mu;
        j2_F += w * 2 * b * F * mu;
        i_F += w * 2 * F * mu;
    }
    double k = 1.0 / (3.0 * n);
    j1_1 *= k, j1_F *= k, j2_F *= k, i_F *= k;
    return (1 - 0.5 * FV) * (1 - 0.5 * i_F) + r * ((1 - FV) * j1_F + FV * j1_1) + r * r * FV * j2_F;
}

/* ------------------------------------------------------------------ */
/* Tests                                                              */

static void test_building_blocks(void **state)
{
    (void)state;
    /* Fresnel: normal incidence ((n-1)/(n+1))^2, TIR, equals the Fresnel
     * equations elsewhere */
    assert_true(fabsf(sp__fresnel_dielectric(1.0f, 1.5f) - 0.04f) < 1e-6f);
    assert_true(sp__fresnel_dielectric(0.3f, 1.0f / 1.5f) == 1.0f);
    for (int i = 0; i <= 20; i++) {
        float c = (float)i / 20.0f;
        float etas[] = {1.33f, 1.45f, 2.4f, 1.0f / 1.45f};
        for (int e = 0; e < 4; e++)
            assert_true(fabs(sp__fresnel_dielectric(c, etas[e]) - ref_fresnel(c, etas[e])) < 2e-5);
    }
    /* D is normalised: integral of D(m) cos(theta_m) over the hemisphere = 1 */
    float alphas[] = {0.05f, 0.2f, 0.6f, 1.0f};
    for (int a = 0; a < 4; a++) {
        double a2 = (double)alphas[a] * alphas[a], sum = 0;
        const int n = 20000;
        /* substitute t = tan^2 theta: D cos dw = 2 pi D cos sin dtheta; use mu = cos */
        for (int i = 0; i < n; i++) {
            double mu = (i + 0.5) / n;
            sp__v3 m = v3((float)sqrt(1 - mu * mu), 0, (float)mu);
            sum += sp__ggx_D(m, (float)a2) * mu * 2 * PI_D / n;
        }
        assert_true(fabs(sum - 1.0) < 0.01);
        assert_true(fabs(sp__ggx_lambda(v3(0.6f, 0, 0.8f), (float)a2) - ref_lambda(0.8, a2)) < 1e-5);
    }
    /* the tiny-alpha peak stays finite and accurate */
    float a2 = 1.01e-7f;
    assert_true(fabsf(sp__ggx_D(v3(0, 0, 1), a2) * (float)PI_D * a2 - 1.0f) < 1e-4f);
    assert_true(sp__ggx_D(v3(0.6f, 0, 0.8f), 0.25f) > 0.0f && sp__ggx_D(v3(1, 0, 0), 0.25f) == 0.0f);
}

/* eval() against the independent double-precision reference. */
static void test_eval_reference(void **state)
{
    (void)state;
    sp_sequence *seq = seq_new(SP_SEQUENCE_SOBOL_OWEN, 3, 11);
    int compared = 0;
    for (size_t c = 0; c < NCASES; c++) {
        sp__bsdf b;
        sp__bsdf_init(&b, &cases[c].p);
        for (size_t v = 0; v < NVIEWS; v++) {
            sp__v3 wo = dir_cos(view_cos[v], view_phi);
            for (int i = 0; i < 200; i++) {
                float u[3];
                double d[3];
                seq_next3(seq, u, d);
                sp__v3 wi = sphere_dir(d[0], d[1]);
                if (fabsf(wi.z) < 1e-3f)
                    continue;
                float pdf;
                sp__v3 f = sp__bsdf_eval(&b, wo, wi, &pdf);
                double r[3];
                ref_eval(&cases[c].p, wo, wi, r);
                float fa[3] = {f.x, f.y, f.z};
                for (int k = 0; k < 3; k++) {
                    double tol = 2e-3 * fabs(r[k]) + 1e-6;
                    if (!(fabs(fa[k] - r[k]) <= tol))
                        fail_msg("%s wo.z=%g wi=(%g %g %g) channel %d: eval %g, reference %g",
                                 cases[c].name, wo.z, wi.x, wi.y, wi.z, k, fa[k], r[k]);
                }
                assert_true(pdf >= 0.0f && isfinite(pdf));
                if (r[0] + r[1] + r[2] == 0.0)
                    assert_true(pdf == 0.0f || cases[c].p.base_color.x == 0.0f);
                compared++;
            }
        }
    }
    assert_true(compared > 20000);
    sp_sequence_free(seq);
}

/* (a) sample/eval consistency; flags; delta directions. */
static void test_sample_eval_consistency(void **state)
{
    (void)state;
    sp_sequence *seq = seq_new(SP_SEQUENCE_SOBOL_OWEN, 3, 1);
    long nondelta = 0, delta = 0;
    for (size_t c = 0; c < NCASES; c++) {
        sp__bsdf b;
        sp__bsdf_init(&b, &cases[c].p);
        for (size_t v = 0; v < NVIEWS; v++) {
            sp__v3 wo = dir_cos(view_cos[v], view_phi);
            for (int i = 0; i < 512; i++) {
                float u[3], pdf;
                double d[3];
                unsigned flags;
                sp__v3 wi;
                seq_next3(seq, u, d);
                sp__v3 w = sp__bsdf_sample(&b, wo, u, &wi, &pdf, &flags);
                assert_true(finite3(w) && finite3(wi) && isfinite(pdf));
                if (!(w.x >= 0 && w.y >= 0 && w.z >= 0 && pdf >= 0))
                    fail_msg("%s wo.z=%g: weight (%g %g %g) pdf %g", cases[c].name, wo.z, w.x, w.y,
                             w.z, pdf);
                if (pdf == 0.0f) {
                    assert_true(flags == 0 && w.x == 0 && w.y == 0 && w.z == 0);
                    continue;
                }
                assert_true(fabsf(sp__v3_length(wi) - 1.0f) < 1e-4f);
                int same = wi.z * wo.z > 0;
                assert_true((flags & SP__BSDF_REFLECT) ? same : !same);
                assert_true(!!(flags & SP__BSDF_REFLECT) + !!(flags & SP__BSDF_TRANSMIT) == 1);
                if (flags & SP__BSDF_SPECULAR) {
                    delta++;
                    assert_true(pdf <= 1.0f);
                    if (flags & SP__BSDF_REFLECT) {
                        assert_true(fabsf(wi.x + wo.x) < 1e-5f && fabsf(wi.y + wo.y) < 1e-5f &&
                                    fabsf(wi.z - wo.z) < 1e-5f);
                    } else {
                        /* Snell: sin_t = sin_o / eta, opposite azimuth */
                        float eta = wo.z > 0 ? cases[c].p.ior : 1.0f / cases[c].p.ior;
                        float so = sqrtf(1 - wo.z * wo.z), st = sqrtf(1 - wi.z * wi.z);
                        assert_true(fabsf(st * eta - so) < 1e-4f);
                        assert_true(wi.x * wo.x + wi.y * wo.y <= 1e-6f);
                    }
                    continue;
                }
                nondelta++;
                assert_true(flags & (SP__BSDF_DIFFUSE | SP__BSDF_GLOSSY));
                float pe;
                sp__v3 f = sp__bsdf_eval(&b, wo, wi, &pe);
                if (!(fabsf(pe - pdf) <= 2e-3f * pdf + 1e-7f))
                    fail_msg("%s wo.z=%g: sample pdf %g, eval pdf %g", cases[c].name, wo.z, pdf, pe);
                sp__v3 we = sp__v3_scale(f, fabsf(wi.z) / pe);
                float wa[3] = {w.x, w.y, w.z}, wb[3] = {we.x, we.y, we.z};
                for (int k = 0; k < 3; k++)
                    if (!(fabsf(wa[k] - wb[k]) <= 3e-3f * wb[k] + 1e-6f))
                        fail_msg("%s wo.z=%g: sample weight %g, eval f|cos|/pdf %g", cases[c].name,
                                 wo.z, wa[k], wb[k]);
            }
        }
    }
    assert_true(nondelta > 30000 && delta > 5000);
    sp_sequence_free(seq);
}

/* (b) the pdf integrates to the probability that sample() succeeds (<= 1),
 * and to 1 where nothing can fail. */
static void test_pdf_integral(void **state)
{
    (void)state;
    const uint64_t n_int = 1u << 16, n_smp = 1u << 14;
    for (size_t c = 0; c < NCASES; c++) {
        if (!cases[c].rough)
            continue;
        sp__bsdf b;
        sp__bsdf_init(&b, &cases[c].p);
        for (size_t v = 0; v < NVIEWS; v++) {
            if (v % 2 == 1 && !is_glass(&cases[c].p))
                continue; /* opaque: a few views are enough */
            sp__v3 wo = dir_cos(view_cos[v], view_phi);
            sp_sequence *seq = seq_new(SP_SEQUENCE_SOBOL_OWEN, 3, 100 + c * 16 + v);
            double integral = 0;
            for (uint64_t i = 0; i < n_int; i++) {
                float u[3], pdf;
                double d[3];
                seq_next3(seq, u, d);
                sp__bsdf_eval(&b, wo, sphere_dir(d[0], d[1]), &pdf);
                integral += pdf;
            }
            integral *= 4.0 * PI_D / (double)n_int;
            double valid = 0;
            assert_int_equal(sp_sequence_seek(seq, 0), SP_OK);
            for (uint64_t i = 0; i < n_smp; i++) {
                float u[3], pdf;
                double d[3];
                unsigned flags;
                sp__v3 wi;
                seq_next3(seq, u, d);
                sp__bsdf_sample(&b, wo, u, &wi, &pdf, &flags);
                valid += pdf > 0;
            }
            valid /= (double)n_smp;
            sp_sequence_free(seq);
            if (!(integral <= 1.0 + 0.01) || !(fabs(integral - valid) <= 0.015))
                fail_msg("%s wo.z=%g: integral of pdf %g, fraction of valid samples %g",
                         cases[c].name, wo.z, integral, valid);
            if (cases[c].p.specular == 0.0f && cases[c].p.metallic == 0.0f &&
                cases[c].p.transmission == 0.0f && !(fabs(integral - 1.0) <= 0.005))
                fail_msg("%s: diffuse pdf integrates to %g", cases[c].name, integral);
        }
    }
}

/* Sum over the lobes of their largest possible directional albedo. */
static void energy_bound(const sp__bsdf_params *p, float mo, double out[3])
{
    double m = p->metallic, t = p->transmission;
    double ft = t * (1 - m), ws = 1 - ft;
    int spec = ws > 1e-6 && (p->specular > 1e-6 || m > 1e-6);
    double ed = ref_diffuse_albedo(fabs(mo), p->roughness);
    double base[3] = {p->base_color.x, p->base_color.y, p->base_color.z};
    for (int c = 0; c < 3; c++)
        out[c] = base[c] * (1 - m) * (1 - t) * ed + (spec ? ws : 0) + ft * fmax(1.0, base[c]);
}

/* (c) energy: MC directional albedo (mean sample weight); (e) the white
 * principled diffuse against its closed form. */
static void test_energy(void **state)
{
    (void)state;
    const uint64_t n = 1u << 14;
    for (size_t c = 0; c < NCASES; c++) {
        sp__bsdf b;
        sp__bsdf_init(&b, &cases[c].p);
        for (size_t v = 0; v < NVIEWS; v++) {
            sp__v3 wo = dir_cos(view_cos[v], view_phi);
            sp_sequence *seq = seq_new(SP_SEQUENCE_SOBOL_OWEN, 3, 1000 + c * 16 + v);
            double sum[3] = {0}, sum2 = 0;
            for (uint64_t i = 0; i < n; i++) {
                float u[3], pdf;
                double d[3];
                unsigned flags;
                sp__v3 wi;
                seq_next3(seq, u, d);
                sp__v3 w = sp__bsdf_sample(&b, wo, u, &wi, &pdf, &flags);
                sum[0] += w.x, sum[1] += w.y, sum[2] += w.z;
                sum2 += (double)w.y * w.y;
            }
            sp_sequence_free(seq);
            double e[3] = {sum[0] / n, sum[1] / n, sum[2] / n};
            double sigma = sqrt(fmax(0.0, sum2 / n - e[1] * e[1]) / n);
            double bound[3];
            energy_bound(&cases[c].p, view_cos[v], bound);
            for (int k = 0; k < 3; k++) {
                double lim = fmax(1.0, bound[k]) + 0.01 + 4 * sigma;
                if (!(e[k] <= lim))
                    fail_msg("%s wo.z=%g channel %d: albedo %g > %g", cases[c].name, wo.z, k, e[k], lim);
                /* every model without the principled diffuse conserves energy */
                if (bound[k] <= 1.0 && !(e[k] <= 1.0 + 0.005 + 4 * sigma))
                    fail_msg("%s wo.z=%g channel %d: albedo %g > 1", cases[c].name, wo.z, k, e[k]);
            }
            const char *nm = cases[c].name;
            /* furnace: white smooth metal reflects everything */
            if (!strcmp(nm, "white metal r0"))
                for (int k = 0; k < 3; k++)
                    assert_true(fabs(e[k] - 1.0) < 1e-5);
            /* white glass, smooth or nearly: ~1 (from inside beyond the
             * critical angle, 1e-4 goes to the refraction floor) */
            if (!strcmp(nm, "glass r0") || (!strcmp(nm, "glass r0.05") && fabsf(wo.z) >= 0.2f))
                for (int k = 0; k < 3; k++)
                    if (!(fabs(e[k] - 1.0) < 2e-3))
                        fail_msg("%s wo.z=%g: white glass albedo %g", nm, wo.z, e[k]);
            /* the white principled diffuse equals its closed form */
            if (!strncmp(nm, "diffuse white", 13)) {
                double ref = ref_diffuse_albedo(fabs(wo.z), cases[c].p.roughness);
                if (!(fabs(e[1] - ref) < 0.004 + 4 * sigma))
                    fail_msg("%s wo.z=%g: albedo %g, closed form %g", nm, wo.z, e[1], ref);
            }
        }
    }
    /* (e) at normal incidence the white principled diffuse is ~1:
     * 41/42 + (5/84) roughness */
    for (int r = 0; r <= 4; r++) {
        double rough = r / 4.0, cf = 41.0 / 42.0 + 5.0 / 84.0 * rough;
        assert_true(fabs(ref_diffuse_albedo(1.0, rough) - cf) < 1e-6);
        assert_true(fabs(cf - 1.0) < 0.04);
        sp__bsdf_params p = P(1, 1, 1, 0, (float)rough, 0, 1.45f, 0);
        sp__bsdf b;
        sp__bsdf_init(&b, &p);
        sp_sequence *seq = seq_new(SP_SEQUENCE_SOBOL_OWEN, 3, 77);
        double sum = 0;
        const int m = 1 << 14;
        for (int i = 0; i < m; i++) {
            float u[3], pdf;
            double d[3];
            unsigned flags;
            sp__v3 wi;
            seq_next3(seq, u, d);
            sum += sp__bsdf_sample(&b, v3(0, 0, 1), u, &wi, &pdf, &flags).x;
        }
        sp_sequence_free(seq);
        if (!(fabs(sum / m - cf) < 2e-3))
            fail_msg("white diffuse r=%g at normal incidence: %g, expected %g", rough, sum / m, cf);
    }
}

/* (d) reciprocity of the reflection (opaque lobes) and two-sidedness. */
static void test_reciprocity(void **state)
{
    (void)state;
    sp_sequence *seq = seq_new(SP_SEQUENCE_SOBOL_OWEN, 4, 5);
    for (size_t c = 0; c < NCASES; c++) {
        if (is_glass(&cases[c].p))
            continue; /* glass reflection is weighted by F(N.wo): not reciprocal */
        sp__bsdf b;
        sp__bsdf_init(&b, &cases[c].p);
        for (int i = 0; i < 2000; i++) {
            double d[4];
            assert_int_equal(sp_sequence_next(seq, d), SP_OK);
            sp__v3 a = sphere_dir(d[0] * 0.5, d[1]), e = sphere_dir(d[2] * 0.5, d[3]);
            if (a.z < 1e-3f || e.z < 1e-3f)
                continue;
            sp__v3 f1 = sp__bsdf_eval(&b, a, e, NULL), f2 = sp__bsdf_eval(&b, e, a, NULL);
            sp__v3 f3 = sp__bsdf_eval(&b, v3(a.x, a.y, -a.z), v3(e.x, e.y, -e.z), NULL);
            float x1[3] = {f1.x, f1.y, f1.z}, x2[3] = {f2.x, f2.y, f2.z}, x3[3] = {f3.x, f3.y, f3.z};
            for (int k = 0; k < 3; k++) {
                if (!(fabsf(x1[k] - x2[k]) <= 1e-4f * x1[k] + 1e-7f))
                    fail_msg("%s: f(wo,wi) %g != f(wi,wo) %g", cases[c].name, x1[k], x2[k]);
                assert_true(x1[k] == x3[k]); /* mirrored frame: two-sided */
            }
        }
    }
    sp_sequence_free(seq);
}

/* Specific values: F0, metal color, smooth glass reflect/refract split,
 * total internal reflection, the albedo definition. */
static void test_known_values(void **state)
{
    (void)state;
    float u[3] = {0.5f, 0.3f, 0.6f}, pdf;
    unsigned flags;
    sp__v3 wi, w;
    sp__bsdf b;
    /* smooth dielectric over black: the specular lobe alone, F0 = 0.08 s */
    float specs[] = {0.25f, 0.5f, 1.0f};
    for (int i = 0; i < 3; i++) {
        sp__bsdf_params p = P(0, 0, 0, 0, 0, specs[i], 1.45f, 0);
        sp__bsdf_init(&b, &p);
        w = sp__bsdf_sample(&b, v3(0, 0, 1), u, &wi, &pdf, &flags);
        assert_true(flags == (SP__BSDF_REFLECT | SP__BSDF_SPECULAR) && pdf == 1.0f);
        assert_true(fabsf(w.x - 0.08f * specs[i]) < 1e-5f);
        assert_true(sp__bsdf_is_delta(&b));
        /* grazing: the dielectric curve of the specular IOR -> 1 */
        w = sp__bsdf_sample(&b, dir_cos(0.05f, 0.0f), u, &wi, &pdf, &flags);
        double x = sqrt(0.08 * specs[i]), es = (1 + x) / (1 - x);
        assert_true(fabs(w.x - ref_fresnel(0.05, es)) < 1e-4);
    }
    /* smooth metal: F0 = base color, white at grazing */
    sp__bsdf_params pm = P(0.9f, 0.5f, 0.2f, 1, 0, 0.5f, 1.45f, 0);
    sp__bsdf_init(&b, &pm);
    w = sp__bsdf_sample(&b, v3(0, 0, 1), u, &wi, &pdf, &flags);
    assert_true(fabsf(w.x - 0.9f) < 1e-5f && fabsf(w.y - 0.5f) < 1e-5f && fabsf(w.z - 0.2f) < 1e-5f);
    sp__v3 al = sp__bsdf_albedo(&b, v3(0, 0, 1));
    assert_true(fabsf(al.x - 0.9f) < 1e-5f && fabsf(al.z - 0.2f) < 1e-5f);
    w = sp__bsdf_sample(&b, dir_cos(0.01f, 1.0f), u, &wi, &pdf, &flags);
    assert_true(w.z > 0.8f);
    /* smooth white glass at normal incidence: reflect with probability F0,
     * both with weight 1 */
    sp__bsdf_params pg = P(1, 1, 1, 0, 0, 0.5f, 1.5f, 1);
    sp__bsdf_init(&b, &pg);
    int nr = 0;
    for (int i = 0; i < 1000; i++) {
        float uu[3] = {(i + 0.5f) / 1000.0f, 0.5f, 0.5f};
        w = sp__bsdf_sample(&b, v3(0, 0, 1), uu, &wi, &pdf, &flags);
        assert_true(fabsf(w.x - 1.0f) < 1e-5f && (flags & SP__BSDF_SPECULAR));
        nr += (flags & SP__BSDF_REFLECT) != 0;
    }
    assert_true(nr == 40);
    al = sp__bsdf_albedo(&b, v3(0, 0, 1));
    assert_true(fabsf(al.x - 1.0f) < 1e-5f);
    /* tinted glass albedo: F + (1 - F) base */
    sp__bsdf_params pt = P(0.5f, 0.5f, 0.5f, 0, 0.3f, 0.5f, 1.5f, 1);
    sp__bsdf_init(&b, &pt);
    al = sp__bsdf_albedo(&b, v3(0, 0, -1));
    assert_true(fabsf(al.x - (0.04f + 0.96f * 0.5f)) < 1e-5f);
    /* from inside beyond the critical angle (cos < 0.745 for eta 1.5):
     * always reflected, weight 1, except the 1e-4 refraction floor */
    sp__bsdf_init(&b, &pg);
    sp__v3 wo = dir_cos(-0.5f, 2.0f);
    for (int i = 0; i < 1000; i++) {
        float uu[3] = {(i + 0.5f) / 1000.0f, 0.5f, 0.5f};
        w = sp__bsdf_sample(&b, wo, uu, &wi, &pdf, &flags);
        assert_true(flags == (SP__BSDF_REFLECT | SP__BSDF_SPECULAR));
        assert_true(fabsf(w.x - 1.0f) < 1e-3f && wi.z < 0);
    }
    /* inside, below the critical angle: refraction leaves at sin_t = 1.5 sin_o */
    wo = dir_cos(-0.9f, 2.0f);
    float uu[3] = {0.99f, 0.5f, 0.5f};
    w = sp__bsdf_sample(&b, wo, uu, &wi, &pdf, &flags);
    assert_true(flags == (SP__BSDF_TRANSMIT | SP__BSDF_SPECULAR) && wi.z > 0);
    assert_true(fabsf(sqrtf(1 - wi.z * wi.z) - 1.5f * sqrtf(1 - 0.81f)) < 1e-4f);
    /* rough glass: nothing transmits from the far side of a TIR microfacet,
     * eval from inside uses eta = 1 / ior */
    sp__bsdf_params pr = P(1, 1, 1, 0, 0.5f, 0.5f, 1.5f, 1);
    sp__bsdf_init(&b, &pr);
    double r[3];
    sp__v3 a = dir_cos(-0.8f, 0.3f), e = dir_cos(0.6f, 3.6f);
    sp__v3 f = sp__bsdf_eval(&b, a, e, &pdf);
    ref_eval(&pr, a, e, r);
    assert_true(r[0] > 0 && fabs(f.x - r[0]) < 1e-3 * r[0] && pdf > 0);
    /* index-matched glass passes straight through (a delta lobe) */
    sp__bsdf_params pi = P(1, 1, 1, 0, 0.5f, 0.5f, 1.0f, 1);
    sp__bsdf_init(&b, &pi);
    w = sp__bsdf_sample(&b, dir_cos(0.6f, 1.0f), u, &wi, &pdf, &flags);
    assert_true(flags == (SP__BSDF_TRANSMIT | SP__BSDF_SPECULAR));
    sp__v3 s = sp__v3_add(wi, dir_cos(0.6f, 1.0f));
    assert_true(sp__v3_length(s) < 1e-5f && fabsf(w.x - 1.0f) < 1e-5f);
    assert_true(sp__bsdf_is_delta(&b));
    sp__bsdf_init(&b, &pr);
    assert_true(!sp__bsdf_is_delta(&b));
    sp__bsdf_init(&b, &pg);
    assert_true(sp__bsdf_is_delta(&b));
    /* Filter Glossy: blurring a smooth glass makes it a rough one */
    sp__bsdf_blur(&b, 0.3f);
    assert_true(!sp__bsdf_is_delta(&b) && fabsf(b.alpha - 0.3f) < 1e-7f);
    sp__bsdf_blur(&b, 0.1f);
    assert_true(fabsf(b.alpha - 0.3f) < 1e-7f);
    {
        sp__bsdf c;
        sp__bsdf_params pc = pg;
        pc.roughness = sqrtf(0.3f);
        sp__bsdf_init(&c, &pc);
        sp__v3 x = dir_cos(0.7f, 0.2f), y = dir_cos(-0.6f, 3.0f);
        f = sp__bsdf_eval(&b, x, y, &pdf);
        sp__v3 g = sp__bsdf_eval(&c, x, y, NULL);
        assert_true(fabsf(f.x - g.x) <= 1e-5f * g.x && g.x > 0);
    }
    /* albedo parts: rough lobes count as diffuse-like, smooth ones not */
    sp__bsdf_params pp = P(0.5f, 0.5f, 0.5f, 0, 0.1f, 0.5f, 1.45f, 0);
    sp__bsdf_init(&b, &pp);
    sp__v3 dl, sl;
    float frac;
    sp__bsdf_albedo_parts(&b, v3(0, 0, 1), &dl, &sl, &frac);
    assert_true(fabsf(dl.x - 0.5f) < 1e-6f && fabsf(sl.x - 0.04f) < 1e-5f);
    assert_true(frac > 0.9f && frac < 1.0f);
    al = sp__bsdf_albedo(&b, v3(0, 0, 1));
    assert_true(fabsf(al.x - 0.54f) < 1e-5f);
    /* a black metal is still sampled (its Fresnel brightens at grazing) */
    sp__bsdf_params pb = P(0, 0, 0, 1, 0.5f, 0.5f, 1.45f, 0);
    sp__bsdf_init(&b, &pb);
    w = sp__bsdf_sample(&b, dir_cos(0.2f, 0.0f), u, &wi, &pdf, &flags);
    assert_true(pdf > 0 && w.x > 0);
    /* nothing to sample: a black diffuse */
    sp__bsdf_params pz = P(0, 0, 0, 0, 0.5f, 0, 1.45f, 0);
    sp__bsdf_init(&b, &pz);
    w = sp__bsdf_sample(&b, v3(0, 0, 1), u, &wi, &pdf, &flags);
    assert_true(pdf == 0 && flags == 0 && w.x == 0 && finite3(wi));
    assert_true(!sp__bsdf_is_delta(&b));
}

/* (f) no NaN/Inf at grazing, below-horizon and degenerate inputs. */
static void test_robustness(void **state)
{
    (void)state;
    static const float zs[] = {1.0f, 0.5f, 1e-3f, 1e-6f, 1e-8f, 0.0f, -0.0f, -1e-8f, -1e-6f,
                               -1e-3f, -0.5f, -1.0f};
    static const float rough[] = {0.0f, 1e-3f, 0.0178f, 0.0179f, 0.02f, 0.5f, 1.0f};
    static const float iors[] = {1.0f, 1.00005f, 1.45f, 3.0f, 0.5f};
    static const float us[] = {0.0f, 1e-7f, 0.5f, 0x1.fffffep-1f, 1.0f};
    long n = 0;
    for (int ri = 0; ri < 7; ri++)
        for (int ii = 0; ii < 5; ii++)
            for (int kind = 0; kind < 4; kind++) {
                sp__bsdf_params p = P(0.8f, 0.6f, 0.4f, kind == 1 ? 1.0f : (kind == 3 ? 0.5f : 0.0f),
                                      rough[ri], 0.5f, iors[ii], kind >= 2 ? 1.0f : 0.0f);
                sp__bsdf b;
                sp__bsdf_init(&b, &p);
                for (int a = 0; a < 12; a++)
                    for (int e = 0; e < 12; e++) {
                        sp__v3 wo = dir_cos(zs[a], 0.3f), wi = dir_cos(zs[e], 2.9f);
                        sp__v3 wi2 = dir_cos(zs[e], 0.3f + SP__PI); /* coplanar, mirror side */
                        float pdf;
                        sp__v3 f = sp__bsdf_eval(&b, wo, wi, &pdf);
                        assert_true(finite3(f) && isfinite(pdf) && pdf >= 0);
                        f = sp__bsdf_eval(&b, wo, wi2, &pdf);
                        assert_true(finite3(f) && isfinite(pdf) && pdf >= 0);
                        f = sp__bsdf_eval(&b, wo, sp__v3_neg(wo), &pdf);
                        assert_true(finite3(f) && isfinite(pdf));
                        for (int k = 0; k < 5; k++) {
                            float u[3] = {us[k], us[(k + e) % 5], us[(k + a) % 5]};
                            unsigned flags;
                            sp__v3 out;
                            sp__v3 w = sp__bsdf_sample(&b, wo, u, &out, &pdf, &flags);
                            assert_true(finite3(w) && finite3(out) && isfinite(pdf) && pdf >= 0);
                            n++;
                        }
                        sp__v3 al = sp__bsdf_albedo(&b, wo);
                        assert_true(finite3(al));
                    }
            }
    assert_true(n > 100000);
    /* NaN parameters and directions */
    sp__bsdf_params pn = P(NAN, 0.5f, 0.5f, NAN, NAN, NAN, NAN, NAN);
    sp__bsdf b;
    sp__bsdf_init(&b, &pn);
    float pdf, u[3] = {0.3f, 0.3f, 0.3f};
    unsigned flags;
    sp__v3 wi, w = sp__bsdf_sample(&b, v3(0, 0.6f, 0.8f), u, &wi, &pdf, &flags);
    assert_true(finite3(w) && finite3(wi) && isfinite(pdf));
    sp__v3 f = sp__bsdf_eval(&b, v3(NAN, 0, 1), v3(0, 0, 1), &pdf);
    assert_true(finite3(f) && pdf == 0);
    f = sp__bsdf_eval(&b, v3(0, 0, 1), v3(NAN, 0, 1), &pdf);
    assert_true(finite3(f) && pdf == 0);
}

/* Chi-square: sample() follows the pdf, binned over (cos theta, phi) on
 * the whole sphere, plus a bin for failed samples. */
static double chi2_critical(double dof, double z)
{
    /* Wilson-Hilferty approximation of the chi-square quantile */
    double k = 2.0 / (9.0 * dof);
    double t = 1.0 - k + z * sqrt(k);
    return dof * t * t * t;
}

static void chi2_case(const char *name, sp__bsdf_params p, float cz, float phi, uint64_t seed)
{
    enum { NT = 20, NP = 24, SUB = 6 };
    const long n = 200000;
    static double expect[NT * NP + 1], obs[NT * NP + 1];
    sp__bsdf b;
    sp__bsdf_init(&b, &p);
    sp__v3 wo = dir_cos(cz, phi);
    /* expected counts: Gauss-free midpoint rule on SUB x SUB subcells */
    double total = 0;
    for (int i = 0; i < NT; i++)
        for (int j = 0; j < NP; j++) {
            double s = 0;
            for (int a = 0; a < SUB; a++)
                for (int c = 0; c < SUB; c++) {
                    double z = -1.0 + 2.0 * (i + (a + 0.5) / SUB) / NT;
                    double ph = 2.0 * PI_D * (j + (c + 0.5) / SUB) / NP;
                    double r = sqrt(fmax(0.0, 1.0 - z * z));
                    float pdf;
                    sp__bsdf_eval(&b, wo, v3((float)(r * cos(ph)), (float)(r * sin(ph)), (float)z), &pdf);
                    s += pdf;
                }
            double area = (2.0 / NT) * (2.0 * PI_D / NP);
            expect[i * NP + j] = s / (SUB * SUB) * area * n;
            total += expect[i * NP + j];
            obs[i * NP + j] = 0;
        }
    expect[NT * NP] = fmax(0.0, n - total);
    obs[NT * NP] = 0;
    sp_sequence *seq = seq_new(SP_SEQUENCE_RANDOM, 3, seed);
    for (long k = 0; k < n; k++) {
        float u[3], pdf;
        double d[3];
        unsigned flags;
        sp__v3 wi;
        seq_next3(seq, u, d);
        sp__bsdf_sample(&b, wo, u, &wi, &pdf, &flags);
        if (pdf == 0.0f) {
            obs[NT * NP]++;
            continue;
        }
        assert_true(!(flags & SP__BSDF_SPECULAR));
        int i = (int)((wi.z + 1.0f) * 0.5f * NT), j;
        double ph = atan2(wi.y, wi.x);
        if (ph < 0)
            ph += 2.0 * PI_D;
        j = (int)(ph / (2.0 * PI_D) * NP);
        i = i < 0 ? 0 : (i >= NT ? NT - 1 : i);
        j = j < 0 ? 0 : (j >= NP ? NP - 1 : j);
        obs[i * NP + j]++;
    }
    sp_sequence_free(seq);
    /* pool the bins expected to hold fewer than 5 samples */
    double chi2 = 0, pool_e = 0, pool_o = 0;
    int dof = -1;
    for (int k = 0; k <= NT * NP; k++) {
        if (expect[k] < 5.0) {
            pool_e += expect[k];
            pool_o += obs[k];
            continue;
        }
        chi2 += (obs[k] - expect[k]) * (obs[k] - expect[k]) / expect[k];
        dof++;
    }
    if (pool_e > 0) {
        chi2 += (pool_o - pool_e) * (pool_o - pool_e) / fmax(pool_e, 5.0);
        dof++;
    }
    double crit = chi2_critical(dof, 3.09); /* p = 0.001 */
    print_message("chi2 %-24s %8.1f (dof %d, critical %.1f, failed %.4f)\n", name, chi2, dof, crit,
                  obs[NT * NP] / n);
    if (!(dof > 50 && chi2 < crit))
        fail_msg("%s: chi-square %g with %d dof > %g", name, chi2, dof, crit);
}

static void test_chi_square(void **state)
{
    (void)state;
    chi2_case("rough metal r0.5", (sp__bsdf_params)P(0.9f, 0.6f, 0.3f, 1, 0.5f, 0.5f, 1.45f, 0), 0.6f,
              0.4f, 1);
    chi2_case("plastic r0.4 grazing", (sp__bsdf_params)P(0.8f, 0.2f, 0.1f, 0, 0.4f, 0.5f, 1.45f, 0),
              0.3f, 2.0f, 2);
    chi2_case("rough glass r0.5", (sp__bsdf_params)P(1, 1, 1, 0, 0.5f, 0.5f, 1.5f, 1), 0.8f, 1.0f, 3);
    chi2_case("rough glass inside r0.6", (sp__bsdf_params)P(0.9f, 0.9f, 1, 0, 0.6f, 0.5f, 1.45f, 1),
              -0.9f, 5.0f, 4);
    chi2_case("mix t0.5 r0.4", (sp__bsdf_params)P(0.7f, 0.6f, 0.5f, 0.2f, 0.4f, 0.5f, 1.45f, 0.5f),
              0.45f, 3.0f, 5);
}


/* Bump shadowing (Cycles' bump_shadowing_term) on the diffuse lobe: the
 * identity when the true normal is the shading normal; 0 for light below
 * the true surface; the smooth -g^3 + g^2 + g in between; sample and eval
 * agree. */
static void test_bump_shadowing(void **state)
{
    (void)state;
    sp__bsdf_params p = {sp__v3_make(0.8f, 0.8f, 0.8f), 0, 0.5f, 0, 1.45f, 0};
    sp__bsdf plain, same, tilted;
    sp__bsdf_init(&plain, &p);
    sp__bsdf_init(&same, &p);
    sp__bsdf_init(&tilted, &p);
    sp__bsdf_set_geometric_normal(&same, sp__v3_make(0, 0, 1));
    float t = 0.5f; /* the true normal tilted by ~27 degrees towards +x */
    sp__v3 ng = sp__v3_normalize(sp__v3_make(t, 0, 1));
    sp__bsdf_set_geometric_normal(&tilted, ng);
    sp__v3 wo = sp__v3_normalize(sp__v3_make(0.2f, 0.1f, 1));
    float pdf1, pdf2;
    /* identity */
    sp__v3 wi = sp__v3_normalize(sp__v3_make(-0.5f, 0.3f, 0.7f));
    sp__v3 a = sp__bsdf_eval(&plain, wo, wi, &pdf1), b = sp__bsdf_eval(&same, wo, wi, &pdf2);
    assert_true(fabsf(a.x - b.x) <= 1e-7f * fabsf(a.x) + 1e-12f);
    /* below the true surface (ng . wi < 0) but above the shading normal */
    wi = sp__v3_normalize(sp__v3_make(-1.0f, 0, 0.3f));
    assert_true(sp__v3_dot(wi, ng) < 0);
    b = sp__bsdf_eval(&tilted, wo, wi, &pdf2);
    assert_true(b.x == 0.0f);
    /* in between: the smooth term */
    wi = sp__v3_normalize(sp__v3_make(-0.2f, 0, 1.0f));
    float g = sp__v3_dot(ng, wi) / (wi.z * ng.z);
    assert_true(g > 0 && g < 1);
    float want = -g * g * g + g * g + g;
    a = sp__bsdf_eval(&plain, wo, wi, &pdf1);
    b = sp__bsdf_eval(&tilted, wo, wi, &pdf2);
    assert_true(fabsf(b.x - a.x * want) <= 1e-5f * a.x);
    assert_true(pdf1 == pdf2); /* the sampling density is unchanged */
    /* sample and eval agree with the term */
    sp_sequence *seq;
    assert_int_equal(sp_sequence_new(SP_SEQUENCE_RANDOM, 3, 11, &seq), SP_OK);
    for (uint64_t i = 0; i < 2000; i++) {
        double u[3];
        sp_sequence_point(seq, i, u);
        float uf[3] = {(float)u[0], (float)u[1], (float)u[2]};
        sp__v3 d;
        float pdf;
        unsigned flags;
        sp__v3 w = sp__bsdf_sample(&tilted, wo, uf, &d, &pdf, &flags);
        if (!(pdf > 0) || (flags & SP__BSDF_SPECULAR))
            continue;
        float pe;
        sp__v3 f = sp__bsdf_eval(&tilted, wo, d, &pe);
        float expect = f.x * fabsf(d.z) / pe;
        assert_true(fabsf(w.x - expect) <= 1e-4f * (fabsf(expect) + 1e-6f));
    }
    sp_sequence_free(seq);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_building_blocks),
        cmocka_unit_test(test_bump_shadowing),
        cmocka_unit_test(test_eval_reference),
        cmocka_unit_test(test_sample_eval_consistency),
        cmocka_unit_test(test_pdf_integral),
        cmocka_unit_test(test_energy),
        cmocka_unit_test(test_reciprocity),
        cmocka_unit_test(test_known_values),
        cmocka_unit_test(test_robustness),
        cmocka_unit_test(test_chi_square),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
