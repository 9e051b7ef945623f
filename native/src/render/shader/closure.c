/*
 * closure.c - shader-graph closures and their mixture (closure.h).  The
 * formulas follow Cycles 3.4's kernel/closure/ files named in closure.h;
 * written from their published algorithms (Walter et al. 2007 microfacets,
 * Heitz 2018 visible-normal sampling for GGX, Oren and Nayar 1994 in
 * Cycles' "improved" form, Ashikhmin et al. 2000 velvet).
 */
#include <math.h>
#include <pthread.h>
#include <string.h>

#include "render/shader/closure.h"
#include "render/shader/microfacet_multi.h"

#define INV_PI 0.31830988618379067f

static float clamp01(float x) { return x < 0 ? 0 : x > 1 ? 1 : x; }

static float avg3(sp__v3 v) { return (v.x + v.y + v.z) * (1.0f / 3.0f); }

/* --- microfacet distributions (anisotropic, local frame) ----------------- */

static float mf_D(sp__microfacet d, sp__v3 m, float ax, float ay)
{
    if (m.z <= 0)
        return 0;
    float x = m.x / ax, y = m.y / ay;
    float cos2 = m.z * m.z;
    if (d == SP__MF_BECKMANN) {
        float tan2 = (x * x + y * y) / cos2;
        return expf(-tan2) / (SP__PI * ax * ay * cos2 * cos2);
    }
    float t = x * x + y * y + cos2;
    return 1.0f / (SP__PI * ax * ay * t * t);
}

static float mf_lambda(sp__microfacet d, sp__v3 w, float ax, float ay)
{
    float z2 = w.z * w.z;
    if (z2 <= 0)
        return 0;
    float a2tan2 = (ax * ax * w.x * w.x + ay * ay * w.y * w.y) / z2;
    if (d == SP__MF_BECKMANN) {
        if (a2tan2 <= 0)
            return 0;
        float a = 1.0f / sqrtf(a2tan2);
        return a < 1.6f ? (1.0f - 1.259f * a + 0.396f * a * a) / (3.535f * a + 2.181f * a * a)
                        : 0.0f;
    }
    return 0.5f * (sqrtf(1.0f + a2tan2) - 1.0f);
}

/* A microfacet normal: GGX visible normals (Heitz 2018), Beckmann from
 * D(m) cos(theta_m) (Gaussian slopes). *pm: the density of m for the pdf
 * formulas below (GGX: D G1(wo) |wo.m| / wo.z; Beckmann: D cos). */
static sp__v3 mf_sample(sp__microfacet d, sp__v3 wo, float ax, float ay, float u1, float u2)
{
    if (d == SP__MF_BECKMANN) {
        float r = sqrtf(-logf(1.0f - u1 * 0.99999994f));
        float phi = 2.0f * SP__PI * u2;
        return sp__v3_normalize(sp__v3_make(-ax * r * cosf(phi), -ay * r * sinf(phi), 1.0f));
    }
    sp__v3 vh = sp__v3_normalize(sp__v3_make(ax * wo.x, ay * wo.y, wo.z));
    float l2 = vh.x * vh.x + vh.y * vh.y;
    sp__v3 t1 = l2 > 0 ? sp__v3_scale(sp__v3_make(-vh.y, vh.x, 0), 1.0f / sqrtf(l2))
                       : sp__v3_make(1, 0, 0);
    sp__v3 t2 = sp__v3_cross(vh, t1);
    float r = sqrtf(u1), phi = 2.0f * SP__PI * u2;
    float p1 = r * cosf(phi), p2 = r * sinf(phi);
    float s = 0.5f * (1.0f + vh.z);
    p2 = (1.0f - s) * sqrtf(sp__fmaxf(0.0f, 1.0f - p1 * p1)) + s * p2;
    sp__v3 nh = sp__v3_add(sp__v3_add(sp__v3_scale(t1, p1), sp__v3_scale(t2, p2)),
                           sp__v3_scale(vh, sqrtf(sp__fmaxf(0.0f, 1.0f - p1 * p1 - p2 * p2))));
    return sp__v3_normalize(sp__v3_make(ax * nh.x, ay * nh.y, sp__fmaxf(1e-6f, nh.z)));
}

/* Density of sampling microfacet normal m given wo (see mf_sample). */
static float mf_pdf_m(sp__microfacet d, sp__v3 wo, sp__v3 m, float ax, float ay)
{
    float D = mf_D(d, m, ax, ay);
    if (d == SP__MF_BECKMANN)
        return D * m.z;
    float dot = sp__v3_dot(wo, m);
    if (dot <= 0 || wo.z <= 0)
        return 0;
    return D * dot / (wo.z * (1.0f + mf_lambda(d, wo, ax, ay)));
}

/* --- Cycles 3.4's anisotropic Beckmann sampling ------------------------------
 *
 * bsdf_microfacet_beckmann_sample (3.x, up to its 4.0 rewrite) samples the
 * visible normals of an ISOTROPIC Beckmann surface of roughness alpha_x (it
 * passes alpha_x as both alphas to the stretched sampler), then weighs the
 * direction with eval / pdf of the anisotropic lobe, G1(wi), and reports the
 * pdf G1(wo) D(m) / (4 cos wo) with the anisotropic D and the sampler's G1.
 * The weight assumes the direction came from the anisotropic lobe, so
 * Cycles' BSDF-sampled paths (all indirect light: here the floor seen in the
 * ball) see a lobe as narrow as alpha_x along both axes, with the energy of
 * the anisotropic one, while light sampling sees the true lobe.  The
 * expected image is that mixture; matching it means sampling the same way.
 *
 * The slopes: on the CPU Cycles inverts the visible-slope CDF through a
 * 256 x 256 table (rows: cos theta of the stretched incident direction in
 * [0, 1], columns: u in [0, 1]) built once from 512 slopes in [-6, 6]
 * (scene/shader.cpp beckmann_table_rows), read bilinearly; the other slope
 * is an inverse error function of 2v - 1.  Rebuilt here the same way. */

#define BECK_TABLE_N 256
#define BECK_SLOPES 512
#define BECK_SLOPE_MAX 6.0f

static float beck_table[BECK_TABLE_N * BECK_TABLE_N];
static pthread_once_t beck_table_once = PTHREAD_ONCE_INIT;

static void beck_table_build(void)
{
    static double x[BECK_SLOPES], cdf[BECK_SLOPES];
    /* the marginal over the other slope: 100 samples of exp(-y^2) in
     * [-6, 6] (a common factor of every slope_x, summed once) */
    float ysum = 0;
    for (int j = 0; j < 100; j++) {
        float y = -BECK_SLOPE_MAX + 2.0f * BECK_SLOPE_MAX * (float)j * (1.0f / 99.0f);
        ysum += expf(-y * y);
    }
    for (int row = 0; row < BECK_TABLE_N; row++) {
        float ct = (float)row / (BECK_TABLE_N - 1.0f);
        float st = sqrtf(sp__fmaxf(0.0f, 1.0f - ct * ct));
        x[0] = -BECK_SLOPE_MAX;
        cdf[0] = 0;
        for (int k = 1; k < BECK_SLOPES; k++) {
            float sx = -BECK_SLOPE_MAX + 2.0f * BECK_SLOPE_MAX * (float)k / (BECK_SLOPES - 1.0f);
            x[k] = sx;
            float vis = sp__fmaxf(0.0f, ct - sx * st);
            cdf[k] = cdf[k - 1] + (double)(vis * expf(-sx * sx) * ysum);
        }
        for (int k = 1; k < BECK_SLOPES; k++)
            cdf[k] /= cdf[BECK_SLOPES - 1];
        int k = 0;
        for (int i = 0; i < BECK_TABLE_N; i++) {
            double u = 1e-7 + 0.9999998 * i / (double)(BECK_TABLE_N - 1);
            while (cdf[k] <= u)
                k++;
            double t = (cdf[k] - u) / (cdf[k] - cdf[k - 1]);
            beck_table[row * BECK_TABLE_N + i] = (float)(t * x[k - 1] + (1.0 - t) * x[k]);
        }
    }
}

/* the two table indices around u in [0, 1] and the fraction between them
 * (lookup_table_read's index arithmetic) */
static void beck_table_index(float u, int *i, int *j, float *t)
{
    float x = clamp01(u) * (BECK_TABLE_N - 1);
    *i = (int)x;
    if (*i > BECK_TABLE_N - 1)
        *i = BECK_TABLE_N - 1;
    *j = *i + 1 < BECK_TABLE_N ? *i + 1 : BECK_TABLE_N - 1;
    *t = x - (float)*i;
}

/* linear interpolation in row `row` at u in [0, 1] (lookup_table_read) */
static float beck_table_row(int row, float u)
{
    int i, j;
    float t;
    beck_table_index(u, &i, &j, &t);
    const float *r = beck_table + row * BECK_TABLE_N;
    if (t == 0.0f)
        return r[i];
    return (1.0f - t) * r[i] + t * r[j];
}

/* slope_x of the visible slopes at cos theta ct, unit roughness (the
 * bilinear read of the table, lookup_table_read_2D) */
static float beck_slope_x(float u, float ct)
{
    pthread_once(&beck_table_once, beck_table_build);
    int i, j;
    float t;
    beck_table_index(ct, &i, &j, &t);
    float a = beck_table_row(i, u);
    if (t == 0.0f)
        return a;
    return (1.0f - t) * a + t * beck_table_row(j, u);
}

/* The inverse error function (double precision: Newton from Winitzki's
 * approximation); |y| < 1. */
static double erfinv_d(double y)
{
    if (y <= -1.0 || y >= 1.0)
        return y < 0 ? -6.0 : 6.0;
    const double a = 0.147, two_pi_a = 2.0 / (SP__PI * a);
    double l = log((1.0 - y) * (1.0 + y));
    double h = two_pi_a + 0.5 * l;
    double x = sqrt(sqrt(h * h - l / a) - h);
    if (y < 0)
        x = -x;
    for (int it = 0; it < 4; it++) {
        double d = 1.1283791670955126 * exp(-x * x);
        if (!(d > 0))
            break;
        x -= (erf(x) - y) / d;
    }
    return x;
}

/* Cycles' microfacet_sample_stretched with beckmann = true and alpha_x for
 * both alphas: a microfacet normal from the visible normals of an isotropic
 * Beckmann surface of roughness `a`, seen from wo (local, wo.z > 0); *g1o
 * the masking of wo there (microfacet_beckmann_sample_slopes' G1). */
static sp__v3 beck_iso_sample_visible(sp__v3 wo, float a, float u1, float u2, float *g1o)
{
    sp__v3 s = sp__v3_normalize(sp__v3_make(a * wo.x, a * wo.y, wo.z));
    float ct = 1.0f, st = 0.0f, cp = 1.0f, sp = 0.0f;
    if (s.z < 0.99999f) {
        ct = s.z;
        st = sqrtf(sp__fmaxf(0.0f, 1.0f - ct * ct));
        cp = s.x / st;
        sp = s.y / st;
    }
    float sx, sy;
    if (ct >= 0.99999f) {
        /* normal incidence: the slopes' Gaussian directly */
        float r = sqrtf(-logf(sp__fmaxf(u1, 1e-30f)));
        float phi = 2.0f * SP__PI * u2;
        sx = r * cosf(phi);
        sy = r * sinf(phi);
        *g1o = 1.0f;
    } else {
        float tan_t = st / ct, cot_t = 1.0f / tan_t;
        float lambda = 0.5f * (erff(cot_t) - 1.0f) +
                       (0.5f * 0.56418958354f) * expf(-cot_t * cot_t) * tan_t;
        *g1o = 1.0f / (1.0f + lambda);
        sx = beck_slope_x(u1, ct);
        sy = (float)erfinv_d(2.0 * (double)u2 - 1.0);
    }
    /* rotate to wo's azimuth, unstretch, the normal of the slopes */
    float rx = cp * sx - sp * sy, ry = sp * sx + cp * sy;
    return sp__v3_normalize(sp__v3_make(-a * rx, -a * ry, 1.0f));
}

static sp__v3 reflect_dir(sp__v3 w, sp__v3 m)
{
    return sp__v3_sub(sp__v3_scale(m, 2.0f * sp__v3_dot(w, m)), w);
}

/* Refraction of wo through m with relative eta (inside / outside); 0 on
 * total internal reflection. */
static int refract_dir(sp__v3 wo, sp__v3 m, float eta, sp__v3 *wt)
{
    float c = sp__v3_dot(wo, m);
    float inv = 1.0f / eta;
    float k = 1.0f - inv * inv * (1.0f - c * c);
    if (k <= 0)
        return 0;
    *wt = sp__v3_normalize(sp__v3_sub(sp__v3_scale(m, inv * c - sqrtf(k)), sp__v3_scale(wo, inv)));
    return 1;
}

/* f (no cosine) and pdf of a reflection lobe, local, wo.z > 0. */
static float mf_reflect_eval(const sp__closure *c, sp__v3 wo, sp__v3 wi, float *pdf)
{
    *pdf = 0;
    if (wi.z <= 0)
        return 0;
    sp__v3 m = sp__v3_normalize(sp__v3_add(wo, wi));
    float D = mf_D(c->dist, m, c->ax, c->ay);
    if (!(D > 0))
        return 0;
    float lo = mf_lambda(c->dist, wo, c->ax, c->ay), li = mf_lambda(c->dist, wi, c->ax, c->ay);
    float dwm = sp__v3_dot(wo, m);
    if (dwm <= 0)
        return 0;
    if (c->beck_aniso) /* Cycles' eval pdf: visible normals, G1(wo) D / (4 cos wo) */
        *pdf = D / ((1.0f + lo) * 4.0f * wo.z);
    else
        *pdf = mf_pdf_m(c->dist, wo, m, c->ax, c->ay) / (4.0f * dwm);
    /* Cycles 3.4's separable Smith G1(wo) G1(wi) (bsdf_microfacet.h), not the
     * height-correlated 1 / (1 + lo + li) */
    return D / ((1.0f + lo) * (1.0f + li) * 4.0f * wo.z * wi.z);
}

/* Refraction lobe, local, wo.z > 0, eta = inside over outside.
 *
 * As Cycles 3.4's bsdf_microfacet_{ggx,beckmann}_eval_transmit: the half
 * vector -(wo + eta wi) of any pair with wo above and wi below, D of it by
 * cos^2 (its sign ignored), |wo.m| |wi.m| in the value and the pdf, and no
 * test that wo and wi lie on the sides of m a refraction needs (Walter's
 * chi+ factors): pairs no refraction produces get a value and a pdf too.
 * The sampler never produces them, so in a render they only add through
 * light sampling, weighted by MIS against that pdf, which is what Cycles
 * renders.  (The sample's own weight, evaluated here for the sampled
 * direction, is the physical one: the sampled pairs pass the tests.) */
static float mf_refract_eval(const sp__closure *c, sp__v3 wo, sp__v3 wi, float eta, float *pdf)
{
    *pdf = 0;
    if (wi.z >= 0 || fabsf(eta - 1.0f) < 1e-4f)
        return 0;
    sp__v3 ht = sp__v3_neg(sp__v3_add(wo, sp__v3_scale(wi, eta)));
    float ht2 = sp__v3_dot(ht, ht);
    if (!(ht2 > 0))
        return 0;
    sp__v3 m = sp__v3_scale(ht, 1.0f / sqrtf(ht2));
    float dwo = fabsf(sp__v3_dot(wo, m)), dwi = fabsf(sp__v3_dot(wi, m));
    if (m.z < 0)
        m = sp__v3_neg(m); /* D depends on cos^2 only */
    float D = mf_D(c->dist, m, c->ax, c->ay);
    if (!(D > 0))
        return 0;
    float lo = mf_lambda(c->dist, wo, c->ax, c->ay), li = mf_lambda(c->dist, wi, c->ax, c->ay);
    float jac = eta * eta * dwi / ht2;
    if (c->dist == SP__MF_BECKMANN) {
        /* the density of this renderer's Beckmann sampler (D cos) */
        *pdf = D * m.z * jac;
    } else {
        /* the visible-normal density, |wo.m| as Cycles' G1o |cosHO| D / cosNO */
        *pdf = D * dwo / (wo.z * (1.0f + lo)) * jac;
    }
    return dwo * jac * D / ((1.0f + lo) * (1.0f + li) * wo.z * fabsf(wi.z));
}

/* --- one closure ------------------------------------------------------------ */

static float bump_term(const sp__closure *c, sp__v3 wi)
{
    if (!c->bump)
        return 1.0f;
    float ngn = c->ng.z;
    if (!(ngn > 0) || wi.z == 0)
        return 0;
    float g = sp__v3_dot(c->ng, wi) / (wi.z * ngn);
    if (g >= 1.0f)
        return 1.0f;
    if (g < 0)
        return 0;
    return -g * g * g + g * g + g;
}

/* eta seen from wo's side. */
static float side_eta(const sp__closure *c, int flipped)
{
    float ior = sp__fmaxf(c->ior, 1e-5f);
    return flipped ? 1.0f / ior : ior;
}

/* The walk's random numbers for closure k of a mixture with seed `seed`
 * and two more words (wi or the sample's u). */
static sp__mf_rng walk_rng(uint32_t seed, int k, uint32_t a, uint32_t b)
{
    sp__mf_rng r = {sp__mf_seed(seed, (uint32_t)k, a, b)};
    return r;
}

/* Multiscatter GGX: f |cos wi| (an estimate) and Cycles' pdf; local, wo.z > 0
 * (mirrored to the viewer's side), eta seen from wo. */
static float multi_eval(const sp__closure *c, sp__v3 wo, sp__v3 wi, float eta, sp__mf_rng *rng,
                        float *pdf, sp__v3 *fcos)
{
    *fcos = sp__v3_make(0, 0, 0);
    if (c->type == SP__CL_GLOSSY) {
        if (wi.z <= 0)
            return *pdf = 0;
        *pdf = sp__mf_glossy_pdf(wo, wi, c->ax, c->ay);
        if (!(*pdf > 0))
            return *pdf = 0;
        *fcos = sp__mf_glossy_eval(wo, wi, c->ax, c->ay, c->color, NULL, rng);
    } else {
        *pdf = sp__mf_glass_pdf(wo, wi, c->ax, eta);
        if (!(*pdf > 0) || !isfinite(*pdf))
            return *pdf = 0;
        *fcos = sp__mf_glass_eval(wo, wi, c->ax, eta, c->color, NULL, rng);
    }
    return *pdf;
}

/* f and pdf of the non-delta part of closure c, local directions; seed:
 * the walk's for a Multiscatter GGX closure. */
static sp__v3 closure_eval(const sp__closure *c, sp__v3 wo, sp__v3 wi, float *pdf, uint32_t seed,
                           int k)
{
    sp__v3 zero = sp__v3_make(0, 0, 0);
    *pdf = 0;
    if (c->type == SP__CL_PRINCIPLED)
        return sp__bsdf_eval(&c->bsdf, wo, wi, pdf);
    if (fabsf(wo.z) < 1e-7f || fabsf(wi.z) < 1e-7f)
        return zero;
    int flipped = wo.z < 0;
    if (flipped) {
        wo.z = -wo.z;
        wi.z = -wi.z;
    }
    float f = 0;
    switch (c->type) {
    case SP__CL_DIFFUSE:
        if (wi.z <= 0)
            return zero;
        *pdf = wi.z * INV_PI;
        if (c->sigma > 0) {
            float t = sp__v3_dot(wo, wi) - wo.z * wi.z;
            if (t > 0)
                t /= sp__fmaxf(wo.z, wi.z) + 1e-30f;
            f = c->on_a + c->on_b * t;
        } else {
            f = INV_PI;
        }
        f *= bump_term(c, wi);
        break;
    case SP__CL_TRANSLUCENT:
        if (wi.z >= 0)
            return zero;
        *pdf = -wi.z * INV_PI;
        f = INV_PI;
        break;
    case SP__CL_VELVET: {
        if (wi.z <= 0)
            return zero;
        *pdf = 0.5f * INV_PI;
        sp__v3 h = sp__v3_normalize(sp__v3_add(wo, wi));
        float cnh = h.z, cho = fabsf(sp__v3_dot(wo, h));
        if (!(fabsf(cnh) < 1.0f - 1e-5f && cho > 1e-5f))
            return zero;
        float r = sp__fmaxf(cnh / cho, 1e-5f);
        float fac1 = 2.0f * fabsf(r * wo.z), fac2 = 2.0f * fabsf(r * wi.z);
        float s2 = 1.0f - cnh * cnh;
        float inv_s2 = 1.0f / (c->sigma * c->sigma);
        float D = expf(-(cnh * cnh / s2) * inv_s2) * inv_s2 * INV_PI / (s2 * s2);
        float G = sp__fminf(1.0f, sp__fminf(fac1, fac2));
        f = 0.25f * D * G / (wo.z * wi.z);
        break;
    }
    case SP__CL_GLOSSY:
    case SP__CL_GLASS:
        if (c->dist == SP__MF_SHARP)
            return zero;
        if (c->multi) {
            sp__mf_rng rng =
                walk_rng(seed, k, sp__mf_float_bits(wi.x) ^ (sp__mf_float_bits(wi.y) * 0x9e3779b1u),
                         sp__mf_float_bits(wi.z) ^ (sp__mf_float_bits(wo.z) * 0x85ebca77u));
            sp__v3 fc;
            multi_eval(c, wo, wi, side_eta(c, flipped), &rng, pdf, &fc);
            return sp__v3_scale(sp__v3_mul(c->weight, fc), 1.0f / fabsf(wi.z));
        }
        if (c->type == SP__CL_GLOSSY) {
            f = mf_reflect_eval(c, wo, wi, pdf);
            break;
        }
        {
            /* the glass closure is two closures in Cycles (reflection weight F,
             * refraction 1 - F), sampled by their weights; together here */
            float eta = side_eta(c, flipped);
            float F = sp__fresnel_dielectric(wo.z, eta);
            float pr, pt;
            float fr = mf_reflect_eval(c, wo, wi, &pr);
            float ft = mf_refract_eval(c, wo, wi, eta, &pt);
            f = F * fr + (1.0f - F) * ft;
            *pdf = F * pr + (1.0f - F) * pt;
        }
        break;
    case SP__CL_REFRACTION:
        if (c->dist == SP__MF_SHARP)
            return zero;
        f = mf_refract_eval(c, wo, wi, side_eta(c, flipped), pdf);
        break;
    default:
        return zero;
    }
    return sp__v3_scale(c->weight, f);
}

/* Sample closure c; returns f|cos|/pdf of this closure alone for a delta
 * sample (*delta = 1), else the direction only (value ignored, *delta 0),
 * except for a Multiscatter GGX closure: the walk's throughput, and *dpdf
 * its pdf (Cycles' approximation).  0 weight and *ok = 0 on failure. */
static sp__v3 closure_sample(const sp__closure *c, sp__v3 wo, const float u[3], sp__v3 *wi,
                             int *delta, unsigned *flags, float *dpdf, int *ok, uint32_t seed,
                             int k)
{
    sp__v3 zero = sp__v3_make(0, 0, 0);
    *ok = 0;
    *delta = 0;
    *dpdf = 1.0f;
    if (c->type == SP__CL_PRINCIPLED) {
        float pdf;
        sp__v3 w = sp__bsdf_sample(&c->bsdf, wo, u, wi, &pdf, flags);
        if (!(sp__v3_max_component(w) > 0))
            return zero;
        *ok = 1;
        *dpdf = pdf;
        if (*flags & SP__BSDF_SPECULAR)
            *delta = 1;
        return w;
    }
    int flipped = wo.z < 0;
    sp__v3 o = wo;
    if (flipped)
        o.z = -o.z;
    if (o.z < 1e-7f)
        return zero;
    sp__v3 w = zero, d;
    int glass_reflect = 0; /* a Glass closure's reflection (tested against Ng below) */
    *flags = 0;
    if (c->multi && c->dist != SP__MF_SHARP) {
        /* Multiscatter GGX: the walk (Cycles ignores randu, randv: the LCG
         * does everything; here the walk's numbers hash u[1], u[2]) */
        sp__mf_rng rng = walk_rng(seed, k, sp__mf_float_bits(u[1]) ^ 0x51ed270bu,
                                  sp__mf_float_bits(u[2]) ^ (sp__mf_float_bits(o.z) * 0x85ebca77u));
        float eta = side_eta(c, flipped);
        if (c->type == SP__CL_GLOSSY) {
            w = sp__mf_glossy_sample(o, c->ax, c->ay, c->color, NULL, &rng, &d);
            if (!(d.z > 0))
                return zero;
            *dpdf = sp__mf_glossy_pdf(o, d, c->ax, c->ay);
        } else {
            w = sp__mf_glass_sample(o, c->ax, eta, c->color, NULL, &rng, &d);
            *dpdf = sp__mf_glass_pdf(o, d, c->ax, eta);
        }
        if (!(sp__v3_max_component(w) > 0) || !(*dpdf > 0) || !isfinite(*dpdf) || d.z == 0)
            return zero;
        if (flipped)
            d.z = -d.z;
        *wi = d;
        *flags = SP__BSDF_GLOSSY | ((d.z * wo.z > 0) ? SP__BSDF_REFLECT : SP__BSDF_TRANSMIT);
        *ok = 1;
        return w;
    }
    switch (c->type) {
    case SP__CL_DIFFUSE:
    case SP__CL_TRANSLUCENT: {
        float r = sqrtf(u[1]), phi = 2.0f * SP__PI * u[2];
        d = sp__v3_make(r * cosf(phi), r * sinf(phi), sqrtf(sp__fmaxf(0.0f, 1.0f - u[1])));
        if (c->type == SP__CL_TRANSLUCENT)
            d.z = -d.z;
        *flags = SP__BSDF_DIFFUSE;
        break;
    }
    case SP__CL_VELVET: {
        float z = u[1], r = sqrtf(sp__fmaxf(0.0f, 1.0f - z * z)), phi = 2.0f * SP__PI * u[2];
        d = sp__v3_make(r * cosf(phi), r * sinf(phi), z);
        *flags = SP__BSDF_DIFFUSE;
        break;
    }
    case SP__CL_TRANSPARENT:
        d = sp__v3_neg(o);
        *delta = 1;
        *flags = SP__BSDF_SPECULAR | SP__BSDF_STRAIGHT;
        w = c->weight;
        break;
    case SP__CL_GLOSSY:
        if (c->dist == SP__MF_SHARP) {
            d = sp__v3_make(-o.x, -o.y, o.z);
            *delta = 1;
            *flags = SP__BSDF_SPECULAR;
            w = c->weight;
        } else if (c->beck_aniso) {
            /* Cycles 3.4: isotropic visible normals of alpha_x, the weight
             * G1(wi) of the anisotropic lobe, its pdf G1(wo) D / (4 cos wo)
             * (see beck_iso_sample_visible) */
            float g1o;
            sp__v3 m = beck_iso_sample_visible(o, c->ax, u[1], u[2], &g1o);
            if (!(sp__v3_dot(o, m) > 0))
                return zero;
            d = reflect_dir(o, m);
            if (!(d.z > 0))
                return zero;
            float D = mf_D(c->dist, m, c->ax, c->ay);
            float g1i = 1.0f / (1.0f + mf_lambda(c->dist, d, c->ax, c->ay));
            *dpdf = g1o * D / (4.0f * o.z);
            if (!(*dpdf > 0) || !isfinite(*dpdf))
                return zero;
            w = sp__v3_make(g1i, g1i, g1i);
            *flags = SP__BSDF_GLOSSY;
        } else {
            sp__v3 m = mf_sample(c->dist, o, c->ax, c->ay, u[1], u[2]);
            d = reflect_dir(o, m);
            *flags = SP__BSDF_GLOSSY;
        }
        break;
    case SP__CL_REFRACTION:
    case SP__CL_GLASS: {
        float eta = side_eta(c, flipped);
        int glass = c->type == SP__CL_GLASS;
        float F = glass ? sp__fresnel_dielectric(o.z, eta) : 0.0f;
        /* glass: reflection with probability F (u[0] was used to pick the
         * closure: rescale a fresh number from u[1], u[2] is not possible,
         * so the lobe uses the high bits of u[1]) */
        float v1 = u[1];
        int reflect = 0;
        if (glass) {
            if (v1 < F) {
                reflect = 1;
                v1 = v1 / F;
            } else {
                v1 = (v1 - F) / (1.0f - F);
            }
            v1 = sp__fminf(v1, 0.99999994f);
        }
        glass_reflect = reflect;
        if (c->dist == SP__MF_SHARP) {
            *delta = 1;
            *flags = SP__BSDF_SPECULAR;
            if (reflect) {
                d = sp__v3_make(-o.x, -o.y, o.z);
            } else if (fabsf(eta - 1.0f) < 1e-4f) {
                d = sp__v3_neg(o);
            } else if (!refract_dir(o, sp__v3_make(0, 0, 1), eta, &d)) {
                return zero;
            }
            /* weight: c->weight; the lobe probability F / (1 - F) cancels
             * the closure weight F / (1 - F) */
            w = c->weight;
            *dpdf = glass ? (reflect ? F : 1.0f - F) : 1.0f;
        } else {
            sp__v3 m = mf_sample(c->dist, o, c->ax, c->ay, v1, u[2]);
            if (reflect) {
                d = reflect_dir(o, m);
            } else if (!refract_dir(o, m, eta, &d)) {
                return zero;
            }
            *flags = SP__BSDF_GLOSSY;
        }
        break;
    }
    default:
        return zero;
    }
    if (*delta == 0 && (d.z == 0 || !isfinite(d.x)))
        return zero;
    if (flipped)
        d.z = -d.z;
    /* Cycles 3.4 (bsdf_reflection_sample, bsdf_microfacet_ggx_sample) drops a
     * sampled reflection that leaves below the geometric normal (turned to
     * the viewer); its refraction and the Multiscatter walk are not tested */
    if (glass_reflect && sp__v3_dot(c->ng, d) * sp__v3_dot(c->ng, wo) <= 0)
        return zero;
    *wi = d;
    *flags |= (d.z * wo.z > 0) ? SP__BSDF_REFLECT : SP__BSDF_TRANSMIT;
    *ok = 1;
    return w;
}

/* --- the mixture --------------------------------------------------------------- */

int sp__mix_build(sp__mix *m, const sp__closure_desc *d, int n, sp__v3 Ng, sp__v3 wo)
{
    m->count = 0;
    m->total = 0;
    int dropped = 0;
    /* the walks' seed: the shading point as the mixture sees it */
    m->seed = sp__mf_seed(sp__mf_float_bits(Ng.x) ^ (sp__mf_float_bits(Ng.y) * 0x9e3779b1u) ^
                              (sp__mf_float_bits(Ng.z) * 0x85ebca77u),
                          sp__mf_float_bits(wo.x), sp__mf_float_bits(wo.y),
                          sp__mf_float_bits(wo.z));

    for (int i = 0; i < n; i++) {
        const sp__closure_desc *q = &d[i];
        if (!(sp__v3_max_component(q->weight) > 1e-6f))
            continue;
        if (m->count == SP__MIX_MAX) {
            dropped++;
            continue;
        }
        sp__closure *c = &m->c[m->count];
        memset(c, 0, sizeof *c);
        c->type = q->type;
        c->weight = q->weight;
        sp__v3 N = q->N;
        if (sp__v3_dot(N, Ng) < 0)
            N = sp__v3_neg(N);
        if (q->type == SP__CL_GLOSSY && q->anisotropy != 0) {
            /* the frame's x along the tangent */
            sp__v3 T = sp__v3_sub(q->T, sp__v3_scale(N, sp__v3_dot(q->T, N)));
            if (sp__v3_length(T) > 1e-6f) {
                c->frame.n = N;
                c->frame.t = sp__v3_normalize(T);
                c->frame.b = sp__v3_cross(N, c->frame.t);
            } else {
                c->frame = sp__frame_from_normal(N);
            }
        } else {
            c->frame = sp__frame_from_normal(N);
        }
        c->bump = q->mapped;
        c->ng = sp__frame_to_local(&c->frame, Ng);
        /* Cycles 3.4: a diffuse closure's roughness is saturated (Oren-Nayar);
         * a microfacet closure squares its roughness input as it is (a
         * negative roughness acts as its absolute value), applies the
         * anisotropy, and only then saturates the alphas in its setup */
        float r = clamp01(q->p.roughness);
        c->ior = q->p.ior;
        c->dist = q->distribution;
        int micro = q->type == SP__CL_GLOSSY || q->type == SP__CL_GLASS ||
                    q->type == SP__CL_REFRACTION;
        float a = micro ? q->p.roughness * q->p.roughness : r * r;
        if (!(a <= 1.0f))
            a = isnan(a) ? 0.0f : sp__fminf(a, 1e6f); /* saturated below */
        c->ax = c->ay = a;
        if (q->type == SP__CL_GLOSSY && q->anisotropy != 0) {
            float an = q->anisotropy < -0.99f ? -0.99f : q->anisotropy > 0.99f ? 0.99f : q->anisotropy;
            if (an < 0) {
                c->ax = a / (1.0f + an);
                c->ay = a * (1.0f + an);
            } else {
                c->ax = a * (1.0f - an);
                c->ay = a / (1.0f - an);
            }
        }
        if (c->dist == SP__MF_MULTI_GGX) {
            /* bsdf_microfacet_multi_ggx(_glass)_setup: alphas in [1e-4, 1] */
            c->dist = SP__MF_GGX;
            if (q->type == SP__CL_GLOSSY || q->type == SP__CL_GLASS) {
                c->multi = 1;
                c->ax = sp__mf_clamp_alpha(c->ax);
                c->ay = q->type == SP__CL_GLASS ? c->ax : sp__mf_clamp_alpha(c->ay);
                c->color = sp__v3_make(clamp01(q->color.x), clamp01(q->color.y), clamp01(q->color.z));
            }
        }
        if (!c->multi) {
            /* bsdf_microfacet_{ggx,beckmann}(_refraction)_setup: saturatef(alpha)
             * (r^2 above 1, or an anisotropic lobe's r^2 / (1 - |anisotropy|)) */
            c->ax = sp__fminf(c->ax, 1.0f);
            c->ay = sp__fminf(c->ay, 1.0f);
        }
        if (c->dist != SP__MF_SHARP && c->ax * c->ay <= SP__BSDF_DELTA_ALPHA2) {
            c->dist = SP__MF_SHARP;
            c->multi = 0;
        }
        c->ax = sp__fmaxf(c->ax, 1e-4f);
        c->ay = sp__fmaxf(c->ay, 1e-4f);
        /* Cycles' anisotropic branch is taken when alpha_x != alpha_y */
        c->beck_aniso = q->type == SP__CL_GLOSSY && c->dist == SP__MF_BECKMANN && c->ax != c->ay;
        float sw = avg3(q->weight);
        switch (q->type) {
        case SP__CL_PRINCIPLED:
            sp__bsdf_init(&c->bsdf, &q->p);
            if (q->mapped)
                sp__bsdf_set_geometric_normal(&c->bsdf, c->ng);
            if (q->distribution == SP__MF_MULTI_GGX)
                sp__bsdf_set_multiscatter(&c->bsdf, sp__mf_seed(m->seed, (uint32_t)m->count, 0x243f6a88u, 0));
            break;
        case SP__CL_DIFFUSE:
            c->sigma = r;
            if (r > 0) {
                float div = 1.0f / (SP__PI + ((3.0f * SP__PI - 4.0f) / 6.0f) * r);
                c->on_a = div;
                c->on_b = r * div;
            }
            break;
        case SP__CL_VELVET:
            c->sigma = sp__fmaxf(clamp01(q->p.roughness), 1e-2f);
            break;
        default:
            break;
        }
        c->sample_weight = sw;
        m->total += sw;
        m->count++;
    }
    return dropped;
}

/* Sum of f |cos| over the closures but `skip`, and in *p the sum of their
 * pdfs times their sample weights. */
static sp__v3 mix_eval_but(const sp__mix *m, sp__v3 wo, sp__v3 wi, int skip, float *psum)
{
    sp__v3 f = sp__v3_make(0, 0, 0);
    float p = 0;
    for (int i = 0; i < m->count; i++) {
        if (i == skip)
            continue;
        const sp__closure *c = &m->c[i];
        sp__v3 lo = sp__frame_to_local(&c->frame, wo), li = sp__frame_to_local(&c->frame, wi);
        float cp;
        sp__v3 cf = closure_eval(c, lo, li, &cp, m->seed, i);
        if (c->type == SP__CL_PRINCIPLED)
            cf = sp__v3_mul(cf, c->weight);
        f = sp__v3_add(f, sp__v3_scale(cf, fabsf(li.z)));
        p += cp * c->sample_weight;
    }
    *psum = p;
    return f;
}

sp__v3 sp__mix_eval(const sp__mix *m, sp__v3 wo, sp__v3 wi, float *pdf)
{
    float p;
    sp__v3 f = mix_eval_but(m, wo, wi, -1, &p);
    if (pdf)
        *pdf = m->total > 0 ? p / m->total : 0;
    return f;
}

sp__v3 sp__mix_sample(const sp__mix *m, sp__v3 wo, const float u[3], sp__v3 *wi, float *pdf,
                      unsigned *flags)
{
    sp__v3 zero = sp__v3_make(0, 0, 0);
    *pdf = 0;
    *flags = 0;
    *wi = wo;
    if (m->count == 0 || !(m->total > 0))
        return zero;
    /* pick a closure with u[0], rescaled for the closure's own use */
    float x = u[0] * m->total;
    int k = 0;
    while (k + 1 < m->count && x >= m->c[k].sample_weight) {
        x -= m->c[k].sample_weight;
        k++;
    }
    const sp__closure *c = &m->c[k];
    float pk = c->sample_weight / m->total;
    float uu[3] = {sp__fminf(x / c->sample_weight, 0.99999994f), u[1], u[2]};
    if (!(uu[0] >= 0))
        uu[0] = 0;
    sp__v3 lo = sp__frame_to_local(&c->frame, wo);
    sp__v3 li;
    int delta, ok;
    float dp;
    unsigned fl = 0;
    sp__v3 w = closure_sample(c, lo, uu, &li, &delta, &fl, &dp, &ok, m->seed, k);
    if (!ok)
        return zero;
    sp__v3 d = sp__v3_normalize(sp__frame_to_world(&c->frame, li));
    *wi = d;
    if (delta) {
        /* the closure's own throughput over the probability of the pick */
        if (c->type == SP__CL_PRINCIPLED)
            w = sp__v3_mul(w, c->weight);
        *flags = fl;
        *pdf = pk * dp;
        if (c->type == SP__CL_TRANSPARENT && m->count > 1) {
            /* Cycles 3.4: a Transparent sample is one of pdf 1 and value 1
             * (bsdf_transparent_sample), combined like any other sample
             * with the other closures' values and pdfs in its direction
             * (shader_bsdf_sample_closure, _shader_bsdf_multi_eval) */
            float po;
            sp__v3 fo = mix_eval_but(m, wo, d, k, &po);
            float p = (c->sample_weight + po) / m->total;
            return sp__v3_scale(sp__v3_add(w, fo), 1.0f / p);
        }
        return sp__v3_scale(w, 1.0f / pk);
    }
    float p;
    sp__v3 fc;
    if (c->multi || c->beck_aniso || (c->type == SP__CL_PRINCIPLED && c->bsdf.multi)) {
        /* the walk's throughput times its pdf stands for its f |cos|
         * (Cycles), the other closures evaluated (_shader_bsdf_multi_eval);
         * likewise an anisotropic Beckmann sample's G1(wi) times its pdf;
         * a Principled BSDF with walking lobes: its sample's weight times its
         * pdf, which is the same combination inside it */
        float po;
        sp__v3 fo = mix_eval_but(m, wo, d, k, &po);
        fc = sp__v3_add(sp__v3_scale(sp__v3_mul(c->weight, w), dp), fo);
        p = (dp * c->sample_weight + po) / m->total;
    } else {
        fc = sp__mix_eval(m, wo, d, &p);
    }
    if (!(p > 0) || !(sp__v3_max_component(fc) > 0))
        return zero;
    *pdf = p;
    *flags = fl & ~SP__BSDF_SPECULAR;
    return sp__v3_scale(fc, 1.0f / p);
}

sp__v3 sp__mix_albedo(const sp__mix *m, sp__v3 wo)
{
    sp__v3 a = sp__v3_make(0, 0, 0);
    for (int i = 0; i < m->count; i++) {
        const sp__closure *c = &m->c[i];
        sp__v3 lo = sp__frame_to_local(&c->frame, wo);
        sp__v3 ca;
        if (c->type == SP__CL_PRINCIPLED) {
            ca = sp__v3_mul(sp__bsdf_albedo(&c->bsdf, lo), c->weight);
        } else {
            (void)lo; /* glass: F + (1 - F) of the same colour */
            ca = c->weight;
        }
        a = sp__v3_add(a, ca);
    }
    return a;
}
