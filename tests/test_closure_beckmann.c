/*
 * test_closure_beckmann.c - the anisotropic Beckmann closure of shader graphs
 * is sampled as Cycles 3.4 samples it (render/shader/closure.c, docs/bsdf.md
 * "Known differences"): the directions follow the visible normals of an
 * ISOTROPIC Beckmann surface of roughness alpha_x, each weighted by G1(wi) of
 * the anisotropic lobe, with the pdf G1(wo) D(m) / (4 cos wo).  The oracle is
 * the isotropic visible-normal density written here from its definition
 * (Heitz 2014: D_wo(m) = G1(wo) max(0, wo.m) D(m) / cos wo, in slope space,
 * normalised numerically) and integrated by quadrature: the moments of the
 * sampled directions and the mean weight (the image of a white furnace
 * seen by BSDF sampling alone) agree with it, and the true anisotropic lobe
 * (what was sampled before) is far from it.  Also: Cycles' setup clamps the
 * alphas to 1 (saturatef), so an anisotropic lobe whose r^2 / (1 - a)
 * exceeds 1 is the lobe of alpha 1 along that axis.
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

#define PI_D 3.14159265358979323846

static uint64_t rng = 0x2545f4914f6cdd1dull;
static float rnd(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (float)(rng >> 40) / 16777216.0f;
}

static sp__closure_desc aniso(sp__microfacet dist, float rough, float an)
{
    sp__closure_desc d;
    memset(&d, 0, sizeof d);
    d.type = SP__CL_GLOSSY;
    d.weight = sp__v3_make(1, 1, 1);
    d.N = sp__v3_make(0, 0, 1);
    d.T = sp__v3_make(1, 0, 0); /* the frame is the world's: x = T */
    d.p.roughness = rough;
    d.distribution = dist;
    d.anisotropy = an;
    return d;
}

/* Cycles' rational Smith G1 of the anisotropic Beckmann lobe (the weight
 * of a sample): a = 1 / (alpha_w tan theta), 1 above a = 1.6 */
static double g1_rational(double ax, double ay, const double w[3])
{
    double r2 = w[0] * w[0] + w[1] * w[1];
    if (r2 <= 0)
        return 1;
    double al = sqrt((w[0] * w[0] * ax * ax + w[1] * w[1] * ay * ay) / r2);
    double a = w[2] / (al * sqrt(r2));
    if (a >= 1.6)
        return 1;
    return (3.535 * a + 2.181 * a * a) / (1.0 + 2.276 * a + 2.577 * a * a);
}

/* Moments of the reflected direction under the visible normals of a
 * Beckmann surface (alphas bx, by) seen from wo, by quadrature over the
 * slopes; mom: E[x], E[y], E[x^2], E[y^2], E[G1(wi; ax, ay) (wi.z > 0)],
 * mom[5] the exact Smith G1(wo) of that surface (the normalisation), mom[6]
 * the share of reflections above the horizon. */
static void oracle(const double wo[3], double bx, double by, double ax, double ay, double mom[7])
{
    const int n = 600;
    double sum = 0, up = 0, acc[5] = {0, 0, 0, 0, 0};
    double cell = (12.0 * bx / n) * (12.0 * by / n);
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            /* slopes in [-6 alpha, 6 alpha]; the density of slopes is
             * exp(-(sx/bx)^2 - (sy/by)^2) / (pi bx by), the visibility
             * wo.m / m.z */
            double sx = bx * (-6.0 + 12.0 * (i + 0.5) / n), sy = by * (-6.0 + 12.0 * (j + 0.5) / n);
            double vis = wo[2] - sx * wo[0] - sy * wo[1];
            if (vis <= 0)
                continue;
            double p = vis * exp(-(sx / bx) * (sx / bx) - (sy / by) * (sy / by));
            double l = sqrt(1 + sx * sx + sy * sy);
            double m[3] = {-sx / l, -sy / l, 1 / l};
            double c = wo[0] * m[0] + wo[1] * m[1] + wo[2] * m[2];
            double wi[3] = {2 * c * m[0] - wo[0], 2 * c * m[1] - wo[1], 2 * c * m[2] - wo[2]};
            sum += p;
            acc[0] += p * wi[0];
            acc[1] += p * wi[1];
            acc[2] += p * wi[0] * wi[0];
            acc[3] += p * wi[1] * wi[1];
            if (wi[2] > 0) {
                acc[4] += p * g1_rational(ax, ay, wi);
                up += p;
            }
        }
    }
    for (int k = 0; k < 5; k++)
        mom[k] = acc[k] / sum;
    /* the projected area of the visible microfacets is cos wo / G1(wo) */
    mom[5] = wo[2] / (sum * cell / (PI_D * bx * by));
    mom[6] = up / sum;
}

/* The same moments from the closure's sampler (over its successful
 * samples) and the mean weight (over all); checks each sample's weight and
 * reported pdf. */
static void sampled(const sp__mix *m, sp__v3 wo, int n, double g1o_iso, double mom[5])
{
    double acc[5] = {0, 0, 0, 0, 0};
    int ok = 0;
    double ax = m->c[0].ax, ay = m->c[0].ay;
    double o[3] = {wo.x, wo.y, wo.z};
    double g1o_rat = g1_rational(ax, ay, o);
    for (int i = 0; i < n; i++) {
        float u[3] = {rnd(), rnd(), rnd()}, pdf;
        unsigned flags;
        sp__v3 wi;
        sp__v3 w = sp__mix_sample(m, wo, u, &wi, &pdf, &flags);
        if (!(w.x > 0))
            continue; /* below the horizon: no sample, as Cycles */
        ok++;
        acc[0] += wi.x;
        acc[1] += wi.y;
        acc[2] += wi.x * wi.x;
        acc[3] += wi.y * wi.y;
        acc[4] += w.x;
        /* the weight is G1(wi) of the anisotropic lobe; the reported pdf
         * is eval's but for the masking of wo: the sampler's exact
         * isotropic G1 instead of eval's rational anisotropic one */
        double d[3] = {wi.x, wi.y, wi.z};
        assert_true(fabs(w.x - g1_rational(ax, ay, d)) < 1e-5);
        float pe;
        sp__mix_eval(m, wo, wi, &pe);
        assert_true(pe > 0);
        assert_true(fabs(pdf / pe - g1o_iso / g1o_rat) < 1e-3 * (g1o_iso / g1o_rat));
    }
    for (int k = 0; k < 4; k++)
        mom[k] = acc[k] / ok;
    mom[4] = acc[4] / n;
}

static void check_against(sp__v3 wo, float rough, float an)
{
    sp__closure_desc d = aniso(SP__MF_BECKMANN, rough, an);
    sp__mix m;
    sp__mix_build(&m, &d, 1, sp__v3_make(0, 0, 1), wo);
    double ax = m.c[0].ax, ay = m.c[0].ay;
    double a = (double)rough * rough;
    /* Cycles' alphas: r^2 (1 - a), r^2 / (1 - a) */
    assert_true(fabs(ax - a * (1 - an)) < 1e-6 && fabs(ay - a / (1 - an)) < 1e-6);

    double w3[3] = {wo.x, wo.y, wo.z};
    double iso[7], lobe[7], got[5];
    oracle(w3, ax, ax, ax, ay, iso);   /* Cycles: isotropic, alpha_x */
    oracle(w3, ax, ay, ax, ay, lobe);  /* the anisotropic lobe itself */
    sampled(&m, wo, 400000, iso[5], got);
    /* the weight's expectation counts the failures (zero) too: the
     * oracle's E[G1 (wi.z > 0)] */
    fprintf(stderr,
            "r %.2f an %.2f wo (%.2f %.2f %.2f)  ax %.4f ay %.4f  G1(wo) %.5f\n"
            "  E[x]   sampled %+.5f  isotropic %+.5f  lobe %+.5f\n"
            "  E[y]   sampled %+.5f  isotropic %+.5f  lobe %+.5f\n"
            "  E[x2]  sampled %.5f  isotropic %.5f  lobe %.5f\n"
            "  E[y2]  sampled %.5f  isotropic %.5f  lobe %.5f\n"
            "  E[w]   sampled %.5f  isotropic %.5f  lobe %.5f\n",
            rough, an, wo.x, wo.y, wo.z, ax, ay, iso[5], got[0], iso[0], lobe[0], got[1], iso[1],
            lobe[1], got[2], iso[2], lobe[2], got[3], iso[3], lobe[3], got[4], iso[4], lobe[4]);
    /* Cycles' table inverts the CDF to a few 1e-3 of a unit slope; the
     * Monte Carlo error of 4e5 samples is below 1e-3 here */
    for (int k = 0; k < 4; k++)
        assert_true(fabs(got[k] - iso[k]) < 3e-3 + 0.01 * fabs(iso[k]));
    assert_true(fabs(got[4] - iso[4]) < 5e-3);
    /* and the anisotropic lobe is far from it (what was sampled before):
     * some moment off by 5 tolerances */
    double far = 0;
    for (int k = 0; k < 4; k++)
        far = fmax(far, fabs(lobe[k] - iso[k]) / (3e-3 + 0.01 * fabs(iso[k])));
    assert_true(far > 5);
}

static void test_sampled_as_cycles(void **state)
{
    (void)state;
    /* the library's tangent_aniso (alphas 0.0125, 0.3125), a wide lobe,
     * and a negative anisotropy (alpha_x the larger); normal-ish and
     * grazing views (rows of the table far from cos 1) */
    check_against(sp__v3_normalize(sp__v3_make(0.4f, -0.2f, 0.85f)), 0.25f, 0.8f);
    check_against(sp__v3_normalize(sp__v3_make(0.4f, -0.2f, 0.85f)), 0.5f, 0.6f);
    check_against(sp__v3_normalize(sp__v3_make(-0.3f, 0.8f, 0.45f)), 0.5f, 0.6f);
    check_against(sp__v3_normalize(sp__v3_make(0.85f, 0.2f, 0.3f)), 0.6f, 0.5f);
}

/* the eval is the anisotropic lobe with the visible-normal pdf of the
 * rational G1 (bsdf_microfacet_beckmann_eval_reflect): f |cos| and pdf at
 * a few directions against the formulas, and the pdf integrates to the
 * share of reflections above the horizon times G1(wo) rational / exact */
static void test_eval(void **state)
{
    (void)state;
    sp__closure_desc d = aniso(SP__MF_BECKMANN, 0.6f, 0.5f);
    sp__v3 wo = sp__v3_normalize(sp__v3_make(0.4f, -0.2f, 0.85f));
    sp__mix m;
    sp__mix_build(&m, &d, 1, sp__v3_make(0, 0, 1), wo);
    double ax = m.c[0].ax, ay = m.c[0].ay;
    double o[3] = {wo.x, wo.y, wo.z};
    double lobe[7];
    oracle(o, ax, ay, ax, ay, lobe);
    for (int k = 0; k < 6; k++) {
        sp__v3 wi = sp__v3_normalize(sp__v3_make(-0.5f + 0.2f * k, 0.3f - 0.15f * k, 0.7f));
        float pdf;
        sp__v3 f = sp__mix_eval(&m, wo, wi, &pdf);
        double i[3] = {wi.x, wi.y, wi.z};
        double h[3] = {o[0] + i[0], o[1] + i[1], o[2] + i[2]};
        double hl = sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
        for (int c = 0; c < 3; c++)
            h[c] /= hl;
        double sx = h[0] / (h[2] * ax), sy = h[1] / (h[2] * ay);
        double D = exp(-sx * sx - sy * sy) / (PI_D * ax * ay * pow(h[2], 4));
        double g1o = g1_rational(ax, ay, o), g1i = g1_rational(ax, ay, i);
        double want_f = D * g1o * g1i / (4 * o[2]); /* f |cos wi| */
        double want_p = D * g1o / (4 * o[2]);
        assert_true(fabs(f.x - want_f) < 1e-4 * want_f + 1e-6);
        assert_true(fabs(pdf - want_p) < 1e-4 * want_p + 1e-6);
    }
    double integral = 0;
    int n = 400000;
    for (int k = 0; k < n; k++) {
        float z = rnd(), r = sqrtf(fmaxf(0.0f, 1.0f - z * z)), phi = 6.2831853f * rnd();
        float p;
        sp__mix_eval(&m, wo, sp__v3_make(r * cosf(phi), r * sinf(phi), z), &p);
        integral += p * 2.0 * PI_D;
    }
    integral /= n;
    /* the visible-normal density with G1(wo) rational instead of exact,
     * over the reflections above the horizon */
    double want = g1_rational(ax, ay, o) / lobe[5] * lobe[6];
    fprintf(stderr, "eval pdf integral %.4f, want %.4f (G1(wo) rational %.5f, exact %.5f, "
            "above the horizon %.4f)\n", integral, want, g1_rational(ax, ay, o), lobe[5], lobe[6]);
    assert_true(fabs(integral - want) < 0.01);
}

/* bsdf_microfacet_*_setup: saturatef(alpha).  Roughness 1, anisotropy
 * 0.8: alpha_y = 1 / 0.2 = 5 is clamped to 1, so the lobe is the one of
 * alphas (0.2, 1): compared with the GGX formulas of those alphas. */
static void test_alpha_clamped(void **state)
{
    (void)state;
    sp__closure_desc d = aniso(SP__MF_GGX, 1.0f, 0.8f);
    sp__v3 wo = sp__v3_normalize(sp__v3_make(0.3f, 0.1f, 0.9f));
    sp__mix m;
    sp__mix_build(&m, &d, 1, sp__v3_make(0, 0, 1), wo);
    double ax = 0.2, ay = 1.0;
    double o[3] = {wo.x, wo.y, wo.z};
    for (int k = 0; k < 5; k++) {
        sp__v3 wi = sp__v3_normalize(sp__v3_make(-0.2f, 0.6f - 0.3f * k, 0.5f));
        float pdf;
        sp__v3 f = sp__mix_eval(&m, wo, wi, &pdf);
        double i[3] = {wi.x, wi.y, wi.z};
        double want = tu_ggx_aniso_reflect(o, i, ax, ay);
        assert_true(fabs(f.x - want) < 1e-4 * want);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sampled_as_cycles),
        cmocka_unit_test(test_eval),
        cmocka_unit_test(test_alpha_clamped),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
