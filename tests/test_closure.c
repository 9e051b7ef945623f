/*
 * test_closure.c - the closures of shader graphs and their mixture
 * (render/shader/closure.c): for every closure type, sampling agrees with
 * evaluation (the sample's weight is the mixture's f |cos| / pdf for the
 * direction drawn, the density integrates to the sampler's success rate
 * over the sphere; rough refraction's Cycles pdf a little more) and the
 * white furnace gives the energy the model conserves (Lambert and
 * translucent 1, Oren-Nayar and single-scatter microfacets a little less, a
 * mixture the weighted sum).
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
#include "testutil.h"

static uint64_t rng = 88172645463325252ull;
static float rnd(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (float)(rng >> 40) / 16777216.0f;
}

static sp__closure_desc desc(sp__closure_type t, float rough)
{
    sp__closure_desc d;
    memset(&d, 0, sizeof d);
    d.type = t;
    d.weight = sp__v3_make(1, 1, 1);
    d.N = sp__v3_make(0, 0, 1);
    d.p.roughness = rough;
    d.p.ior = 1.5f;
    d.p.base_color = sp__v3_make(1, 1, 1);
    d.p.specular = 0.5f;
    d.T = sp__v3_make(1, 0, 0);
    return d;
}

typedef struct stats {
    double albedo;        /* mean sample weight (x): the furnace */
    double pdf_integral;  /* Monte Carlo integral of the pdf over the sphere */
    double success;       /* fraction of non-delta samples that succeeded */
    double worst;         /* largest relative |w - f|cos|/pdf| */
} stats;

static stats measure(const sp__mix *m, sp__v3 wo, int n)
{
    stats s = {0, 0, 0, 0};
    int ok = 0;
    for (int i = 0; i < n; i++) {
        float u[3] = {rnd(), rnd(), rnd()}, pdf;
        unsigned flags;
        sp__v3 wi;
        sp__v3 w = sp__mix_sample(m, wo, u, &wi, &pdf, &flags);
        s.albedo += w.x;
        if (w.x > 0 && !(flags & SP__BSDF_SPECULAR)) {
            ok++;
            float p2;
            sp__v3 f = sp__mix_eval(m, wo, wi, &p2);
            double want = f.x / p2;
            double e = fabs(w.x - want) / (fabs(want) + 1e-6);
            if (e > s.worst)
                s.worst = e;
            if (fabs(pdf - p2) > 1e-4 * (p2 + 1e-6) && e < 1e-3)
                s.worst = fmax(s.worst, fabs(pdf - p2) / (p2 + 1e-6));
        }
        /* uniform sphere direction for the pdf integral */
        float z = 1.0f - 2.0f * rnd(), r = sqrtf(fmaxf(0.0f, 1.0f - z * z)), phi = 6.2831853f * rnd();
        float p;
        sp__mix_eval(m, wo, sp__v3_make(r * cosf(phi), r * sinf(phi), z), &p);
        s.pdf_integral += p * 4.0 * 3.14159265358979 ;
    }
    s.albedo /= n;
    s.pdf_integral /= n;
    s.success = (double)ok / n;
    return s;
}

/* pdf_hi: the bound of the pdf's integral (1 + the Monte Carlo error; more
 * for rough refraction, whose Cycles pdf is not 0 on pairs the sampler never
 * draws: test_refraction_cycles_eval) */
static void check_pdf(sp__closure_desc *d, int nd, sp__v3 wo, double albedo_lo, double albedo_hi,
                      double pdf_hi, const char *what)
{
    sp__mix m;
    sp__mix_build(&m, d, nd, sp__v3_make(0, 0, 1), wo);
    stats s = measure(&m, wo, 200000);
    fprintf(stderr, "%-28s albedo %.4f  pdf integral %.4f  success %.4f  worst %.2g\n", what,
            s.albedo, s.pdf_integral, s.success, s.worst);
    assert_true(s.worst < 1e-3);
    assert_true(s.albedo >= albedo_lo && s.albedo <= albedo_hi);
    /* the density integrates to at most 1, and to at least the share of
     * samples that came back with a value (directions where f is 0, e.g.
     * below the horizon of a microfacet, count as failures there), within
     * the Monte Carlo error */
    assert_true(s.pdf_integral < pdf_hi);
    assert_true(s.pdf_integral > s.success - 0.03);
}

static void check(sp__closure_desc *d, int nd, sp__v3 wo, double albedo_lo, double albedo_hi,
                  const char *what)
{
    check_pdf(d, nd, wo, albedo_lo, albedo_hi, 1.03, what);
}

static void test_lobes(void **state)
{
    (void)state;
    sp__v3 wo = sp__v3_normalize(sp__v3_make(0.4f, -0.2f, 0.85f));
    sp__closure_desc d[2];
    d[0] = desc(SP__CL_DIFFUSE, 0);
    check(d, 1, wo, 0.99, 1.01, "Lambert");
    d[0] = desc(SP__CL_DIFFUSE, 0.6f);
    check(d, 1, wo, 0.85, 1.0, "Oren-Nayar 0.6");
    d[0] = desc(SP__CL_TRANSLUCENT, 0);
    check(d, 1, wo, 0.99, 1.01, "Translucent");
    d[0] = desc(SP__CL_VELVET, 0.5f);
    check(d, 1, wo, 0.01, 1.0, "Velvet 0.5");
    check(d, 1, sp__v3_normalize(sp__v3_make(0.95f, 0, 0.2f)), 0.01, 1.0, "Velvet 0.5 grazing");
    /* (roughness 0.5: a lobe wide enough for the uniform-sphere estimate
     * of the pdf integral to be accurate at this sample count) */
    d[0] = desc(SP__CL_GLOSSY, 0.5f);
    check(d, 1, wo, 0.85, 1.01, "Glossy GGX 0.5");
    d[0] = desc(SP__CL_GLOSSY, 0.5f);
    d[0].distribution = SP__MF_BECKMANN;
    check(d, 1, wo, 0.85, 1.01, "Glossy Beckmann 0.5");
    d[0] = desc(SP__CL_GLOSSY, 0.4f);
    d[0].anisotropy = 0.7f;
    check(d, 1, wo, 0.75, 1.01, "Anisotropic GGX 0.4/0.7");
    d[0] = desc(SP__CL_REFRACTION, 0.5f);
    check_pdf(d, 1, wo, 0.85, 1.01, 1.06, "Refraction GGX 0.5");
    d[0] = desc(SP__CL_GLASS, 0.5f);
    check_pdf(d, 1, wo, 0.85, 1.01, 1.06, "Glass GGX 0.5");
    d[0] = desc(SP__CL_GLASS, 0.0f);
    check(d, 1, wo, 0.999, 1.001, "Glass sharp");
    d[0] = desc(SP__CL_TRANSPARENT, 0);
    check(d, 1, wo, 0.999, 1.001, "Transparent");
    d[0] = desc(SP__CL_PRINCIPLED, 0.5f);
    d[0].p.specular = 0;
    check(d, 1, wo, 0.95, 1.05, "Principled diffuse");
    /* a mixture: 0.3 Lambert + 0.7 Translucent has albedo 1, and its
     * weights (0.3, 0.7) split the reflected / transmitted energy */
    d[0] = desc(SP__CL_DIFFUSE, 0);
    d[0].weight = sp__v3_make(0.3f, 0.3f, 0.3f);
    d[1] = desc(SP__CL_TRANSLUCENT, 0);
    d[1].weight = sp__v3_make(0.7f, 0.7f, 0.7f);
    check(d, 2, wo, 0.99, 1.01, "Mix 0.3 Lambert 0.7 Transl.");
    sp__mix m;
    sp__mix_build(&m, d, 2, sp__v3_make(0, 0, 1), wo);
    double refl = 0;
    int n = 100000;
    for (int i = 0; i < n; i++) {
        float u[3] = {rnd(), rnd(), rnd()}, pdf;
        unsigned flags;
        sp__v3 wi;
        sp__v3 w = sp__mix_sample(&m, wo, u, &wi, &pdf, &flags);
        if (wi.z > 0)
            refl += w.x;
    }
    assert_true(fabs(refl / n - 0.3) < 0.01);
    /* seen from behind, opaque lobes are two-sided (mirrored) */
    d[0] = desc(SP__CL_DIFFUSE, 0);
    check(d, 1, sp__v3_make(wo.x, wo.y, -wo.z), 0.99, 1.01, "Lambert from behind");
}

/* Cycles 3.4's bsdf_microfacet_ggx_eval_transmit, written out in double for
 * the test: f |cos wi| and the pdf of a GGX refraction of alpha a (no side
 * tests: any wo above, wi below). */
static double cycles_ggx_transmit(const double wo[3], const double wi[3], double a, double eta,
                                  double *pdf)
{
    double ht[3] = {-(eta * wi[0] + wo[0]), -(eta * wi[1] + wo[1]), -(eta * wi[2] + wo[2])};
    double ht2 = ht[0] * ht[0] + ht[1] * ht[1] + ht[2] * ht[2], l = sqrt(ht2);
    double m[3] = {ht[0] / l, ht[1] / l, ht[2] / l};
    double cho = m[0] * wo[0] + m[1] * wo[1] + m[2] * wo[2];
    double chi = m[0] * wi[0] + m[1] * wi[1] + m[2] * wi[2];
    double a2 = a * a, c2 = m[2] * m[2], t2 = (1 - c2) / c2;
    double D = a2 / (3.14159265358979 * c2 * c2 * (a2 + t2) * (a2 + t2));
    double no = wo[2], ni = wi[2];
    double G1o = 2 / (1 + sqrt(1 + a2 * (1 - no * no) / (no * no)));
    double G1i = 2 / (1 + sqrt(1 + a2 * (1 - ni * ni) / (ni * ni)));
    double common = D * eta * eta / (no * ht2);
    *pdf = G1o * fabs(cho * chi) * common;
    return G1o * G1i * fabs(cho * chi) * common;
}

/* The graph's rough refraction follows Cycles 3.4's transmission eval,
 * including the pairs no refraction produces (Walter's chi+ factors are not
 * tested there): value and pdf against the formula, for a valid pair and for
 * pairs where wi lies on wo's side of the half vector; the sampler's own
 * weights stay physical (test_lobes). */
static void test_refraction_cycles_eval(void **state)
{
    (void)state;
    const float rough = 0.6f, eta = 1.5f;
    sp__closure_desc d = desc(SP__CL_REFRACTION, rough);
    d.p.ior = eta;
    const double deg = 3.14159265358979 / 180;
    /* (theta_o, theta_i, phi_i): a valid pair, then two without chi+ */
    const double pairs[][3] = {{30, 150, 180}, {80, 95, 0}, {70, 100, 20}};
    for (int k = 0; k < 3; k++) {
        double to = pairs[k][0] * deg, ti = pairs[k][1] * deg, pi = pairs[k][2] * deg;
        double wo[3] = {sin(to), 0, cos(to)};
        double wi[3] = {sin(ti) * cos(pi), sin(ti) * sin(pi), cos(ti)};
        sp__v3 wof = sp__v3_make((float)wo[0], (float)wo[1], (float)wo[2]);
        sp__v3 wif = sp__v3_make((float)wi[0], (float)wi[1], (float)wi[2]);
        sp__mix m;
        sp__mix_build(&m, &d, 1, sp__v3_make(0, 0, 1), wof);
        float pdf;
        sp__v3 f = sp__mix_eval(&m, wof, wif, &pdf);
        double want_pdf, want = cycles_ggx_transmit(wo, wi, (double)rough * rough, eta, &want_pdf);
        /* the half vector's side: chi+ holds for the first pair only */
        double ht[3] = {-(eta * wi[0] + wo[0]), -(eta * wi[1] + wo[1]), -(eta * wi[2] + wo[2])};
        double s = ht[2] < 0 ? -1 : 1;
        int chi = s * (ht[0] * wo[0] + ht[1] * wo[1] + ht[2] * wo[2]) > 0 &&
                  s * (ht[0] * wi[0] + ht[1] * wi[1] + ht[2] * wi[2]) < 0;
        fprintf(stderr, "refraction pair %d (chi+ %d): f|cos| %.6g (Cycles %.6g), pdf %.6g (%.6g)\n",
                k, chi, f.x, want, pdf, want_pdf);
        assert_int_equal(chi, k == 0);
        assert_true(want > 1e-4);
        assert_true(fabs(f.x - want) <= 1e-3 * want);
        assert_true(fabs(pdf - want_pdf) <= 1e-3 * want_pdf);
    }
}

/* As Cycles 3.4, a Glass closure's sampled reflection that leaves below the
 * geometric normal (turned to the viewer) is dropped; its refractions are
 * not tested against Ng.  A shading normal tilted 25 degrees from Ng and a
 * grazing view make such reflections common; from both sides. */
static void test_glass_reflection_ng(void **state)
{
    (void)state;
    sp__v3 ng = sp__v3_make(0, 0, 1);
    for (int side = 0; side < 2; side++) {
        for (int sharp = 0; sharp < 2; sharp++) {
            sp__closure_desc d = desc(SP__CL_GLASS, sharp ? 0.0f : 0.5f);
            float t = 25.0f * 3.14159265f / 180.0f;
            d.N = sp__v3_make(sinf(t), 0, cosf(t));
            sp__v3 wo = sp__v3_normalize(sp__v3_make(-0.8f, 0.05f, 0.6f));
            if (side) { /* the viewer inside: both normals as the renderer gives them */
                wo = sp__v3_neg(wo);
            }
            sp__mix m;
            sp__mix_build(&m, &d, 1, ng, wo);
            int refl = 0, below = 0, trans = 0, none = 0;
            for (int i = 0; i < 20000; i++) {
                float u[3] = {rnd(), rnd(), rnd()}, pdf;
                unsigned flags;
                sp__v3 wi;
                sp__v3 w = sp__mix_sample(&m, wo, u, &wi, &pdf, &flags);
                if (!(w.x > 0)) {
                    none++;
                    continue;
                }
                if (flags & SP__BSDF_REFLECT) {
                    refl++;
                    if (sp__v3_dot(ng, wi) * sp__v3_dot(ng, wo) <= 0)
                        below++;
                } else {
                    trans++;
                }
            }
            fprintf(stderr, "glass %s, viewer %s: reflections %d (below Ng %d), refractions %d, "
                    "dropped %d\n", sharp ? "sharp" : "GGX 0.5", side ? "inside" : "outside",
                    refl, below, trans, none);
            assert_int_equal(below, 0);
            if (!side) /* (inside, this view is beyond the critical angle) */
                assert_true(trans > 0);
            if (!sharp) /* the sharp mirror direction is below Ng here: all dropped */
                assert_true(refl > 0);
            assert_true(none > 0); /* the reflections below Ng, dropped */
        }
    }
}

/* The eval and pdf of two mixtures agree at a spread of directions on both
 * sides (to within rel of the larger), and their samples are the same. */
static void same_lobe(const sp__closure_desc *a, const sp__closure_desc *b, double rel)
{
    sp__v3 ng = sp__v3_make(0, 0, 1);
    sp__v3 wo = sp__v3_normalize(sp__v3_make(0.4f, -0.2f, 0.8f));
    sp__mix ma, mb;
    sp__mix_build(&ma, a, 1, ng, wo);
    sp__mix_build(&mb, b, 1, ng, wo);
    for (int k = 0; k < 24; k++) {
        float th = 0.05f + 2.9f * (float)k / 24, ph = 0.7f * (float)k;
        sp__v3 wi = sp__v3_make(sinf(th) * cosf(ph), sinf(th) * sinf(ph), cosf(th));
        float pa, pb;
        sp__v3 fa = sp__mix_eval(&ma, wo, wi, &pa), fb = sp__mix_eval(&mb, wo, wi, &pb);
        double big = fmax(fabs(fa.x), fabs(fb.x)), bigp = fmax(pa, pb);
        assert_true(fabs(fa.x - fb.x) <= rel * big);
        assert_true(fabs(pa - pb) <= rel * bigp);
    }
    for (int i = 0; i < 64; i++) {
        float u[3] = {rnd(), rnd(), rnd()}, pa, pb;
        unsigned flags_a, flags_b;
        sp__v3 wa, wb;
        sp__v3 sa = sp__mix_sample(&ma, wo, u, &wa, &pa, &flags_a);
        sp__v3 sb = sp__mix_sample(&mb, wo, u, &wb, &pb, &flags_b);
        assert_true(flags_a == flags_b);
        assert_true(fabs(sa.x - sb.x) <= rel * fmax(fabs(sa.x), fabs(sb.x)) + 1e-7);
        assert_true(sp__v3_length(sp__v3_sub(wa, wb)) <= 1e-5f);
    }
}

/* Cycles 3.4 squares a microfacet closure's roughness input as it is and
 * saturates the alphas after the anisotropy (checked with Blender 3.4:
 * Glossy, Glass and Refraction, GGX / Beckmann / Multiscatter GGX, render
 * the same at roughness -0.5 and 0.5 and at 1.5 and 1.0; an Anisotropic at
 * roughness 1.2 does not render as at 1.0): a negative roughness is not
 * clamped to a sharp lobe, a roughness above 1 is the lobe of alpha 1, and
 * an anisotropic lobe of roughness 1.2, anisotropy 0.5 has the alphas
 * (0.72, 1), checked against the GGX formulas of those alphas. */
static void test_roughness_as_cycles(void **state)
{
    (void)state;
    const sp__closure_type types[3] = {SP__CL_GLOSSY, SP__CL_GLASS, SP__CL_REFRACTION};
    const sp__microfacet dists[2] = {SP__MF_GGX, SP__MF_BECKMANN};
    for (int t = 0; t < 3; t++)
        for (int k = 0; k < 2; k++) {
            sp__closure_desc neg = desc(types[t], -0.5f), pos = desc(types[t], 0.5f);
            sp__closure_desc over = desc(types[t], 1.5f), one = desc(types[t], 1.0f);
            neg.distribution = pos.distribution = over.distribution = one.distribution = dists[k];
            same_lobe(&neg, &pos, 0);
            same_lobe(&over, &one, 0);
        }
    /* not a sharp mirror: a negative roughness spreads the reflection */
    sp__closure_desc neg = desc(SP__CL_GLOSSY, -0.5f);
    neg.distribution = SP__MF_GGX;
    sp__v3 wo = sp__v3_normalize(sp__v3_make(0.4f, -0.2f, 0.8f));
    sp__mix m;
    sp__mix_build(&m, &neg, 1, sp__v3_make(0, 0, 1), wo);
    float pdf;
    sp__v3 f = sp__mix_eval(&m, wo, sp__v3_make(0, 0, 1), &pdf);
    assert_true(f.x > 0 && pdf > 0);
    /* the anisotropic lobe: alphas (1.44 * 0.5, min(1.44 / 0.5, 1)) */
    sp__closure_desc an = desc(SP__CL_GLOSSY, 1.2f);
    an.distribution = SP__MF_GGX;
    an.anisotropy = 0.5f;
    sp__mix_build(&m, &an, 1, sp__v3_make(0, 0, 1), wo);
    double ax = 0.72, ay = 1.0, o[3] = {wo.x, wo.y, wo.z};
    for (int k = 0; k < 5; k++) {
        sp__v3 wi = sp__v3_normalize(sp__v3_make(-0.2f, 0.6f - 0.3f * k, 0.5f));
        sp__v3 fa = sp__mix_eval(&m, wo, wi, &pdf);
        double i[3] = {wi.x, wi.y, wi.z};
        double want = tu_ggx_aniso_reflect(o, i, ax, ay);
        assert_true(fabs(fa.x - want) < 1e-4 * want);
    }
}

/* Cycles 3.4 treats a Transparent sample as one of pdf 1 and value 1 and
 * combines it, like any sample, with the other closures' values and pdfs in
 * its direction (shader_bsdf_sample_closure, _shader_bsdf_multi_eval; later
 * Cycles versions give it pdf 1e6, which removes that): the weight of a
 * straight sample of a mixture is (w_t + f_others(-wo)) / (sw_t / total +
 * pdf_others(-wo)), checked against the mixture's own eval, for a rough
 * Refraction (whose lobe holds -wo) and a Diffuse (which gives nothing
 * there: the weight stays w_t / pick probability). */
static void test_transparent_sample_as_cycles(void **state)
{
    (void)state;
    for (int other = 0; other < 2; other++) {
        sp__closure_desc d[2];
        d[0] = desc(SP__CL_TRANSPARENT, 0);
        d[0].weight = sp__v3_make(0.5f, 0.45f, 0.4f);
        d[1] = desc(other ? SP__CL_DIFFUSE : SP__CL_REFRACTION, 0.3f);
        d[1].p.ior = 1.1f;
        d[1].distribution = SP__MF_GGX;
        d[1].weight = sp__v3_make(0.45f, 0.475f, 0.5f);
        sp__v3 wo = sp__v3_normalize(sp__v3_make(0.2f, -0.1f, 0.9f));
        sp__mix m;
        sp__mix_build(&m, d, 2, sp__v3_make(0, 0, 1), wo);
        float pe;
        sp__v3 fe = sp__mix_eval(&m, wo, sp__v3_neg(wo), &pe);
        double sw_t = (0.5 + 0.45 + 0.4) / 3, sw_o = (0.45 + 0.475 + 0.5) / 3;
        double p = sw_t / (sw_t + sw_o) + pe;
        if (other)
            assert_true(fe.x == 0 && pe == 0);
        else
            assert_true(fe.x > 0 && pe > 1);   /* the straight direction is in the lobe */
        int straight = 0;
        for (int i = 0; i < 4000; i++) {
            float u[3] = {rnd(), rnd(), rnd()}, pdf;
            unsigned flags;
            sp__v3 wi;
            sp__v3 w = sp__mix_sample(&m, wo, u, &wi, &pdf, &flags);
            if (!(flags & SP__BSDF_STRAIGHT))
                continue;
            straight++;
            assert_true(sp__v3_length(sp__v3_add(wi, wo)) < 1e-6f);
            double want[3] = {(0.5 + fe.x) / p, (0.45 + fe.y) / p, (0.4 + fe.z) / p};
            assert_true(fabs(w.x - want[0]) < 1e-4 * want[0]);
            assert_true(fabs(w.y - want[1]) < 1e-4 * want[1]);
            assert_true(fabs(w.z - want[2]) < 1e-4 * want[2]);
        }
        fprintf(stderr, "transparent + %s: %d straight samples, f_other(-wo) %.4f, pdf_other %.4f, "
                "weight %.4f (%.4f without the other closure)\n", other ? "diffuse" : "refraction",
                straight, fe.x, pe, (0.5 + fe.x) / p, 0.5 * (sw_t + sw_o) / sw_t);
        assert_true(straight > 1000);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lobes),
        cmocka_unit_test(test_refraction_cycles_eval),
        cmocka_unit_test(test_glass_reflection_ng),
        cmocka_unit_test(test_roughness_as_cycles),
        cmocka_unit_test(test_transparent_sample_as_cycles),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
