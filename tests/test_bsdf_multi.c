/*
 * test_bsdf_multi.c - Multiscatter GGX (render/shader/microfacet_multi.c)
 * and its closures in the mixture (render/shader/closure.c):
 *
 *  - white furnace: a conductor with colour 1 and no Fresnel keeps its
 *    energy (the mean of sample's throughput near 1 at roughness 1, where
 *    the single-scatter GGX of the same alpha keeps less than 70 %); a
 *    white glass likewise over the sphere;
 *  - eval and sample describe the same walk: the energy sample sends into
 *    bands of the polar angle equals the integral of eval over the band,
 *    where eval does not swap the directions (|l.z| >= v.z: Cycles
 *    evaluates from the shallower direction, and its walk, which puts a
 *    ray that does not leave at the top of the surface, is not exactly
 *    reciprocal: at roughness 1 eval integrates to ~0.92), and for the
 *    glass transmission up to Cycles' missing eta^2 in the refraction
 *    phase function (docs/bsdf.md, "Multiscatter GGX");
 *  - reciprocity: E[f(v, l)] = E[f(l, v)] (f = eval / |l.z|);
 *  - the pdf (Cycles' approximation) integrates to at most 1 and is the one
 *    the mixture reports for the sampled direction (MIS consistency);
 *  - determinism: the same inputs give the same bits.
 * The expected values are also checked against Cycles through whole renders
 * (bench/cycles/multiscatter.sh, docs/cycles-agreement.md).
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "render/shader/closure.h"
#include "render/shader/microfacet_multi.h"

static uint64_t xs = 0x9e3779b97f4a7c15ull;
static float rnd(void)
{
    xs ^= xs << 13;
    xs ^= xs >> 7;
    xs ^= xs << 17;
    return (float)(xs >> 40) / 16777216.0f;
}

static sp__v3 uniform_sphere(void)
{
    float z = 1.0f - 2.0f * rnd(), r = sqrtf(fmaxf(0.0f, 1.0f - z * z)), phi = 6.2831853f * rnd();
    return sp__v3_make(r * cosf(phi), r * sinf(phi), z);
}

static sp__v3 dir_of(float theta_deg, float phi_deg)
{
    float t = theta_deg * 3.14159265f / 180.0f, p = phi_deg * 3.14159265f / 180.0f;
    return sp__v3_make(sinf(t) * cosf(p), sinf(t) * sinf(p), cosf(t));
}

static const sp__v3 WHITE = {1, 1, 1};

/* Integral over the sphere of eval (f |cos|), and of the pdf. */
static void integrate(int glass, sp__v3 v, float ax, float ay, float eta, int n, double *albedo,
                      double *pdf_int)
{
    sp__mf_rng r = {12345u};
    double a = 0, p = 0;
    for (int i = 0; i < n; i++) {
        sp__v3 l = uniform_sphere();
        if (!glass && l.z < 0)
            l.z = -l.z; /* the hemisphere, twice as dense */
        double w = glass ? 4.0 * 3.14159265358979 : 2.0 * 3.14159265358979;
        sp__v3 f = glass ? sp__mf_glass_eval(v, l, ax, eta, WHITE, NULL, &r)
                         : sp__mf_glossy_eval(v, l, ax, ay, WHITE, NULL, &r);
        float pd = glass ? sp__mf_glass_pdf(v, l, ax, eta) : sp__mf_glossy_pdf(v, l, ax, ay);
        a += f.x * w;
        p += pd * w;
    }
    *albedo = a / n;
    *pdf_int = p / n;
}

static double sample_albedo(int glass, sp__v3 v, float ax, float ay, float eta, int n,
                            double *reflected)
{
    sp__mf_rng r = {777u};
    double a = 0, refl = 0;
    for (int i = 0; i < n; i++) {
        sp__v3 l;
        sp__v3 t = glass ? sp__mf_glass_sample(v, ax, eta, WHITE, NULL, &r, &l)
                         : sp__mf_glossy_sample(v, ax, ay, WHITE, NULL, &r, &l);
        a += t.x;
        if (l.z > 0)
            refl += t.x;
    }
    if (reflected)
        *reflected = refl / n;
    return a / n;
}

/* Single-scatter GGX reflection albedo (height-correlated Smith, no
 * Fresnel), by Monte Carlo: what plain GGX keeps. */
static double single_albedo(sp__v3 v, float a, int n)
{
    double s = 0;
    float a2 = a * a;
    for (int i = 0; i < n; i++) {
        sp__v3 l = uniform_sphere();
        if (l.z < 0)
            l.z = -l.z;
        sp__v3 h = sp__v3_normalize(sp__v3_add(v, l));
        float D = sp__ggx_D(h, a2);
        float G = 1.0f / (1.0f + sp__ggx_lambda(v, a2) + sp__ggx_lambda(l, a2));
        s += D * G / (4.0f * v.z) * 2.0 * 3.14159265358979;
    }
    return s / n;
}

static void test_furnace_conductor(void **state)
{
    (void)state;
    sp__v3 v = dir_of(40, 20);
    double alb, pint;
    integrate(0, v, 1.0f, 1.0f, 1.0f, 400000, &alb, &pint);
    double samp = sample_albedo(0, v, 1.0f, 1.0f, 1.0f, 400000, NULL);
    double single = single_albedo(v, 1.0f, 400000);
    fprintf(stderr, "conductor alpha 1: eval albedo %.4f  sample albedo %.4f  single-scatter %.4f"
            "  pdf integral %.4f\n", alb, samp, single, pint);
    assert_true(samp > 0.99 && samp <= 1.0 + 1e-6);
    assert_true(single < 0.7); /* what multiple scattering restores */
    assert_true(alb > single + 0.3 && alb < 1.0);
    assert_true(pint > 0.8 && pint < 1.01);
    /* anisotropic, and a moderate roughness */
    integrate(0, v, 0.25f, 1.0f, 1.0f, 400000, &alb, &pint);
    samp = sample_albedo(0, v, 0.25f, 1.0f, 1.0f, 400000, NULL);
    fprintf(stderr, "conductor alpha 0.25 x 1: eval %.4f  sample %.4f  pdf integral %.4f\n", alb,
            samp, pint);
    assert_true(samp > 0.99 && alb > 0.85 && alb < 1.0);
    assert_true(pint > 0.75 && pint < 1.01);
    integrate(0, dir_of(75, 0), 0.3f, 0.3f, 1.0f, 400000, &alb, &pint);
    samp = sample_albedo(0, dir_of(75, 0), 0.3f, 0.3f, 1.0f, 400000, NULL);
    fprintf(stderr, "conductor alpha 0.3, 75 deg: eval %.4f  sample %.4f  pdf integral %.4f\n",
            alb, samp, pint);
    assert_true(samp > 0.99 && alb > 0.9 && alb < 1.03); /* a narrow lobe: MC noise */
}

static void test_furnace_glass(void **state)
{
    (void)state;
    const float alphas[2] = {0.2f * 0.2f, 0.6f * 0.6f};
    for (int k = 0; k < 2; k++) {
        for (int side = 0; side < 2; side++) {
            /* from outside (eta 1.5) and from inside (1 / 1.5) */
            float eta = side == 0 ? 1.5f : 1.0f / 1.5f;
            sp__v3 v = dir_of(side == 0 ? 35.0f : 20.0f, 10);
            double alb, pint, refl;
            integrate(1, v, alphas[k], alphas[k], eta, 600000, &alb, &pint);
            double samp = sample_albedo(1, v, alphas[k], alphas[k], eta, 600000, &refl);
            fprintf(stderr, "glass alpha %.2f eta %.3f: eval %.4f  sample %.4f (reflected %.4f)"
                    "  pdf integral %.4f\n", alphas[k], eta, alb, samp, refl, pint);
            /* the walk loses only what is still on the surface after 10 bounces */
            assert_true(samp > 0.97 && samp <= 1.0 + 1e-6);
            /* Cycles' approximate glass pdf need not integrate to 1 (its
             * transmission part is not normalised); it must be a density of
             * the right size for MIS */
            assert_true(pint > 0.7 && pint < 1.25);
        }
    }
}

/* eval and sample describe the same lobe: the throughput that sample sends
 * into each band of cos(theta_l) equals the integral of eval over it. */
static void test_eval_matches_sample(void **state)
{
    (void)state;
    enum { BANDS = 8 };
    struct {
        int glass;
        float ax, ay, eta, theta;
    } cases[] = {{0, 0.5f, 0.5f, 1, 30}, {0, 0.1f, 0.6f, 1, 60}, {1, 0.36f, 0.36f, 1.45f, 30},
                 {1, 0.36f, 0.36f, 1.0f / 1.45f, 60}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        sp__v3 v = dir_of(cases[c].theta, 0);
        int glass = cases[c].glass;
        double from_eval[2 * BANDS] = {0}, from_sample[2 * BANDS] = {0};
        sp__mf_rng r = {99u + (uint32_t)c};
        int n = 400000;
        for (int i = 0; i < n; i++) {
            sp__v3 l = uniform_sphere();
            if (!glass && l.z < 0)
                l.z = -l.z;
            sp__v3 f = glass ? sp__mf_glass_eval(v, l, cases[c].ax, cases[c].eta, WHITE, NULL, &r)
                             : sp__mf_glossy_eval(v, l, cases[c].ax, cases[c].ay, WHITE, NULL, &r);
            int b = (int)((l.z + 1.0f) * 0.5f * 2 * BANDS);
            b = b < 0 ? 0 : b >= 2 * BANDS ? 2 * BANDS - 1 : b;
            double scale = l.z < 0 ? (double)cases[c].eta * cases[c].eta : 1.0;
            from_eval[b] += f.x * scale * (glass ? 4.0 : 2.0) * 3.14159265358979 / n;
            sp__v3 d;
            sp__v3 t = glass ? sp__mf_glass_sample(v, cases[c].ax, cases[c].eta, WHITE, NULL, &r, &d)
                             : sp__mf_glossy_sample(v, cases[c].ax, cases[c].ay, WHITE, NULL, &r, &d);
            b = (int)((d.z + 1.0f) * 0.5f * 2 * BANDS);
            b = b < 0 ? 0 : b >= 2 * BANDS ? 2 * BANDS - 1 : b;
            from_sample[b] += t.x / n;
        }
        double worst = 0;
        for (int b = 0; b < 2 * BANDS; b++) {
            /* bands wholly where eval keeps the directions (|l.z| >= v.z) */
            double z0 = -1.0 + b / (double)BANDS, z1 = z0 + 1.0 / BANDS;
            if (!(z0 >= v.z || z1 <= -v.z))
                continue;
            double e = fabs(from_eval[b] - from_sample[b]);
            if (e > worst)
                worst = e;
        }
        fprintf(stderr, "case %zu: largest band difference %.4f (of 1)\n", c, worst);
        assert_true(worst < 0.02);
    }
}

static void test_reciprocity(void **state)
{
    (void)state;
    sp__v3 a = dir_of(20, 0), b = dir_of(65, 130);
    sp__mf_rng r = {5u};
    double fab = 0, fba = 0;
    int n = 200000;
    for (int i = 0; i < n; i++) {
        fab += sp__mf_glossy_eval(a, b, 0.6f, 0.6f, WHITE, NULL, &r).x / b.z;
        fba += sp__mf_glossy_eval(b, a, 0.6f, 0.6f, WHITE, NULL, &r).x / a.z;
    }
    fprintf(stderr, "conductor f(a,b) %.5f  f(b,a) %.5f\n", fab / n, fba / n);
    assert_true(fabs(fab - fba) / fab < 0.02);
    /* glass reflection */
    fab = fba = 0;
    for (int i = 0; i < n; i++) {
        fab += sp__mf_glass_eval(a, b, 0.36f, 1.5f, WHITE, NULL, &r).x / b.z;
        fba += sp__mf_glass_eval(b, a, 0.36f, 1.5f, WHITE, NULL, &r).x / a.z;
    }
    fprintf(stderr, "glass reflection f(a,b) %.5f  f(b,a) %.5f\n", fab / n, fba / n);
    assert_true(fabs(fab - fba) / fab < 0.03);
}

/* The closures in a mixture: the furnace through sp__mix_sample, the pdf
 * reported by sample equals the pdf eval gives for that direction, and the
 * results are a pure function of the inputs. */
static void test_mixture(void **state)
{
    (void)state;
    sp__closure_desc d[2];
    memset(d, 0, sizeof d);
    d[0].type = SP__CL_GLOSSY;
    d[0].weight = d[0].color = WHITE;
    d[0].N = sp__v3_make(0, 0, 1);
    d[0].p.roughness = 1.0f;
    d[0].distribution = SP__MF_MULTI_GGX;
    d[1] = d[0];
    d[1].type = SP__CL_GLASS;
    d[1].p.roughness = 0.6f;
    d[1].p.ior = 1.5f;
    sp__v3 wo = dir_of(40, 0);
    for (int k = 0; k < 2; k++) {
        sp__mix m;
        sp__mix_build(&m, &d[k], 1, sp__v3_make(0, 0, 1), wo);
        assert_int_equal(m.c[0].multi, 1);
        double alb = 0;
        int n = 200000;
        double worst_pdf = 0;
        for (int i = 0; i < n; i++) {
            float u[3] = {rnd(), rnd(), rnd()}, pdf;
            unsigned flags;
            sp__v3 wi;
            sp__v3 w = sp__mix_sample(&m, wo, u, &wi, &pdf, &flags);
            alb += w.x;
            if (w.x > 0) {
                assert_true(flags & SP__BSDF_GLOSSY);
                float p2;
                sp__mix_eval(&m, wo, wi, &p2);
                worst_pdf = fmax(worst_pdf, fabs(p2 - pdf) / p2);
                /* the same inputs, the same bits */
                float pdf2;
                unsigned fl2;
                sp__v3 wi2;
                sp__v3 w2 = sp__mix_sample(&m, wo, u, &wi2, &pdf2, &fl2);
                assert_memory_equal(&w, &w2, sizeof w);
                assert_memory_equal(&wi, &wi2, sizeof wi);
            }
        }
        alb /= n;
        fprintf(stderr, "mixture %s: furnace %.4f  worst pdf mismatch %.2g\n",
                k ? "glass 0.6" : "glossy 1", alb, worst_pdf);
        assert_true(alb > 0.95 && alb < 1.001);
        assert_true(worst_pdf < 1e-2); /* float rounding through the frames */
    }
    /* two-sided: seen from below, the conductor mirrors */
    sp__mix m;
    sp__mix_build(&m, &d[0], 1, sp__v3_make(0, 0, 1), sp__v3_make(wo.x, wo.y, -wo.z));
    float pdf;
    sp__v3 f = sp__mix_eval(&m, sp__v3_make(wo.x, wo.y, -wo.z), sp__v3_normalize(sp__v3_make(-0.3f, 0.1f, -0.9f)), &pdf);
    assert_true(f.x > 0 && pdf > 0);
    /* a colour: each further bounce is weighted by it (the first bounce's
     * by the closure weight): a grey conductor keeps less than its colour */
    d[0].weight = d[0].color = sp__v3_make(0.5f, 0.5f, 0.5f);
    sp__mix_build(&m, &d[0], 1, sp__v3_make(0, 0, 1), wo);
    double alb = 0;
    for (int i = 0; i < 100000; i++) {
        float u[3] = {rnd(), rnd(), rnd()};
        unsigned flags;
        sp__v3 wi;
        alb += sp__mix_sample(&m, wo, u, &wi, &pdf, &flags).x;
    }
    alb /= 100000;
    fprintf(stderr, "grey 0.5 conductor, roughness 1: furnace %.4f\n", alb);
    assert_true(alb < 0.5 && alb > 0.3);
    /* tiny roughness: a mirror, as Cycles' alpha_x alpha_y < 1e-7 case */
    d[0].p.roughness = 0.01f;
    sp__mix_build(&m, &d[0], 1, sp__v3_make(0, 0, 1), wo);
    assert_int_equal(m.c[0].multi, 0);
    assert_int_equal(m.c[0].dist, SP__MF_SHARP);
}

/* The Principled BSDF with distribution Multiscatter GGX (sp__bsdf_set_multiscatter):
 * a white metal and a white glass keep their energy, the sampled pdf is eval's,
 * and Cycles' roughness thresholds pick which lobes walk. */
static double bsdf_furnace(const sp__bsdf *b, sp__v3 wo, int n, double *worst_pdf)
{
    double a = 0;
    *worst_pdf = 0;
    for (int i = 0; i < n; i++) {
        float u[3] = {rnd(), rnd(), rnd()}, pdf;
        unsigned flags;
        sp__v3 wi;
        sp__v3 w = sp__bsdf_sample(b, wo, u, &wi, &pdf, &flags);
        a += w.x;
        if (w.x > 0 && !(flags & SP__BSDF_SPECULAR)) {
            float p2;
            sp__bsdf_eval(b, wo, wi, &p2);
            *worst_pdf = fmax(*worst_pdf, fabs(p2 - pdf) / p2);
        }
    }
    return a / n;
}

static void test_principled(void **state)
{
    (void)state;
    sp__bsdf_params p;
    memset(&p, 0, sizeof p);
    p.base_color = WHITE;
    p.metallic = 1;
    p.roughness = 1;
    p.specular = 0.5f;
    p.ior = 1.5f;
    sp__v3 wo = dir_of(40, 0);
    sp__bsdf b;
    double wp;
    sp__bsdf_init(&b, &p);
    double single = bsdf_furnace(&b, wo, 200000, &wp);
    sp__bsdf_set_multiscatter(&b, 1234u);
    assert_int_equal(b.multi, 1u << SP__LOBE_SPECULAR);
    double multi = bsdf_furnace(&b, wo, 200000, &wp);
    fprintf(stderr, "principled white metal r 1: GGX %.4f  Multiscatter %.4f  (pdf mismatch %.2g)\n",
            single, multi, wp);
    assert_true(single < 0.75 && multi > 0.99 && multi < 1.001 && wp < 1e-5);
    /* the same as a closure of a mixture (a graph's Principled BSDF node): the
     * sampled value is the walk's, not eval's (eval over Cycles' approximate pdf
     * would be biased) */
    sp__closure_desc pd;
    memset(&pd, 0, sizeof pd);
    pd.type = SP__CL_PRINCIPLED;
    pd.weight = pd.color = WHITE;
    pd.N = sp__v3_make(0, 0, 1);
    pd.p = p;
    pd.distribution = SP__MF_MULTI_GGX;
    sp__mix pm;
    sp__mix_build(&pm, &pd, 1, sp__v3_make(0, 0, 1), wo);
    double mixed = 0;
    for (int i = 0; i < 200000; i++) {
        float u[3] = {rnd(), rnd(), rnd()}, pdf;
        unsigned flags;
        sp__v3 wi;
        mixed += sp__mix_sample(&pm, wo, u, &wi, &pdf, &flags).x;
    }
    mixed /= 200000;
    fprintf(stderr, "principled white metal r 1 in a mixture: %.4f\n", mixed);
    assert_true(mixed > 0.99 && mixed < 1.001);
    /* white glass, from outside and from inside */
    p.metallic = 0;
    p.transmission = 1;
    p.roughness = 0.5f;
    for (int side = 0; side < 2; side++) {
        sp__v3 v = side ? sp__v3_make(wo.x, wo.y, -wo.z) : wo;
        sp__bsdf_init(&b, &p);
        single = bsdf_furnace(&b, v, 200000, &wp);
        sp__bsdf_set_multiscatter(&b, 99u);
        /* (transmission 1: no specular lobe) */
        assert_int_equal(b.multi, (1u << SP__LOBE_GLASS_REFLECT) | (1u << SP__LOBE_GLASS_REFRACT));
        multi = bsdf_furnace(&b, v, 200000, &wp);
        fprintf(stderr, "principled white glass r 0.5 %s: GGX %.4f  Multiscatter %.4f  (pdf mismatch %.2g)\n",
                side ? "inside" : "outside", single, multi, wp);
        assert_true(multi > 0.97 && multi < 1.001 && multi > single && wp < 1e-5);
    }
    /* Cycles' thresholds: specular walks above roughness 0.075, glass above 0.05 */
    p.transmission = 0.5f;
    p.roughness = 0.06f;
    sp__bsdf_init(&b, &p);
    sp__bsdf_set_multiscatter(&b, 1u);
    assert_int_equal(b.multi, (1u << SP__LOBE_GLASS_REFLECT) | (1u << SP__LOBE_GLASS_REFRACT));
    p.roughness = 0.04f;
    sp__bsdf_init(&b, &p);
    sp__bsdf_set_multiscatter(&b, 1u);
    assert_int_equal(b.multi, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_furnace_conductor),
        cmocka_unit_test(test_furnace_glass),
        cmocka_unit_test(test_eval_matches_sample),
        cmocka_unit_test(test_reciprocity),
        cmocka_unit_test(test_mixture),
        cmocka_unit_test(test_principled),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
