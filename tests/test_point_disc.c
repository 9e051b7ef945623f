/*
 * test_point_disc.c - a point light with a radius is Cycles 3.4's disc
 * facing the shading point (render/lights.c, docs/renderer.md "Lights"):
 *
 * - the density sp__point_disc_pdf gives (invarea t^2 / cos) is the density
 *   of the directions sp__point_disc_sample draws: the fractions of samples
 *   in cells of the cone the disc subtends against the cells' integrals of
 *   the pdf by quadrature, and the pdf integrates to 1 over the cone;
 * - the estimator direct_light forms with it, radiance x cos / pdf, gives
 *   the irradiance of a uniform disc of radiance L seen on its axis, which
 *   the facing disc always is: E = L pi r^2 / (D^2 + r^2) cos(beta) for a
 *   receiver tilted by beta while the disc is above its horizon (the
 *   projected solid angle of the cone of half-angle atan(r / D)), far,
 *   near and inside the light's radius alike, with the light's radiance
 *   from sp__frame_build_lights (P / (4 pi) / (pi r^2));
 * - the edges: a point at the centre sees nothing, rays away from the disc
 *   or along its plane miss it, a radius 0 light has no disc.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render/render_internal.h"

#define PI_D 3.14159265358979323846

/* xorshift64: a float uniform in [0, 1) */
static float rnd(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return (float)(*s >> 40) / 16777216.0f;
}

/* One point light built by sp__frame_build_lights from a description. */
typedef struct built {
    sp_frame *f;
    sp__desc_light d;
} built;

static const sp__rlight *build_point(built *b, double x, double y, double z, double power,
                                     double radius)
{
    memset(&b->d, 0, sizeof b->d);
    b->d.type = SP__DESC_POINT;
    b->d.color[0] = b->d.color[1] = b->d.color[2] = 1;
    b->d.position[0] = x;
    b->d.position[1] = y;
    b->d.position[2] = z;
    b->d.power = power;
    b->d.radius = radius;
    b->f = calloc(1, sizeof *b->f);
    assert_non_null(b->f);
    b->f->lights = calloc(1, sizeof *b->f->lights);
    assert_non_null(b->f->lights);
    b->f->desc.lights = &b->d;
    b->f->desc.light_count = 1;
    sp__frame_build_lights(b->f);
    assert_int_equal(b->f->light_count, 1);
    assert_int_equal(b->f->point_disc_count, radius > 0 && power > 0 ? 1 : 0);
    return &b->f->lights[0];
}

static void built_free(built *b)
{
    free(b->f->lights);
    free(b->f);
}

static sp__v3 v3(double x, double y, double z)
{
    return sp__v3_make((float)x, (float)y, (float)z);
}

/* The direction at (cos theta, phi) about the unit axis a. */
static sp__v3 dir_about(const sp__frame *fr, double ct, double phi)
{
    double st = sqrt(fmax(0.0, 1.0 - ct * ct));
    return sp__v3_normalize(sp__frame_to_world(
        fr, v3(st * cos(phi), st * sin(phi), ct)));
}

/* The density of the sampled directions against the pdf, cell by cell of
 * the cone (cos theta, phi) about the axis from p to the light's centre. */
static void check_density(double dist, double radius)
{
    built b;
    const sp__rlight *l = build_point(&b, 0.2, -0.3, 1.1, 100, radius);
    sp__v3 axis = sp__v3_normalize(v3(0.3, -0.4, 0.85));
    sp__v3 p = sp__v3_sub(l->position, sp__v3_scale(axis, (float)dist));
    sp__frame fr = sp__frame_from_normal(axis);
    double ctmax = dist / sqrt(dist * dist + radius * radius);
    enum { NC = 6, NP = 8, Q = 24, N = 4000000 };
    double expect[NC][NP], count[NC][NP];
    memset(count, 0, sizeof count);
    /* the cells' integrals of the pdf, midpoint rule in (cos theta, phi) */
    double total = 0;
    for (int i = 0; i < NC; i++)
        for (int j = 0; j < NP; j++) {
            double sum = 0;
            for (int a = 0; a < Q; a++)
                for (int c = 0; c < Q; c++) {
                    double ct = ctmax + (1 - ctmax) * (i + (a + 0.5) / Q) / NC;
                    double phi = 2 * PI_D * (j + (c + 0.5) / Q) / NP;
                    sp__v3 d = dir_about(&fr, ct, phi);
                    float t;
                    if (!sp__point_disc_hit(l, p, d, INFINITY, &t))
                        continue; /* the cone's rim: outside by rounding */
                    sum += sp__point_disc_pdf(l, p, d, t);
                }
            expect[i][j] = sum / (Q * Q) * (1 - ctmax) / NC * 2 * PI_D / NP;
            total += expect[i][j];
        }
    if (!(fabs(total - 1) < 2e-3))
        fail_msg("D %g r %g: the pdf integrates to %.6f over the cone", dist, radius, total);
    /* the samples: independent uniform (u1, u2) */
    uint64_t rng = 0x9e3779b97f4a7c15ull;
    for (int k = 0; k < N; k++) {
        float u1 = rnd(&rng), u2 = rnd(&rng);
        sp__v3 d;
        float t, pdf;
        assert_true(sp__point_disc_sample(l, p, u1, u2, &d, &t, &pdf));
        /* the density of the sample is the pdf of its direction, and the
         * ray along it meets the disc at its distance */
        float th;
        assert_true(sp__point_disc_hit(l, p, d, INFINITY, &th) ||
                    u1 > 1.0f - 1e-5f); /* the rim */
        if (u1 <= 1.0f - 1e-5f) {
            if (!(fabsf(th - t) <= 1e-4f * t))
                fail_msg("hit at %g, sampled at %g", th, t);
            float q = sp__point_disc_pdf(l, p, d, t);
            if (!(fabsf(q - pdf) <= 1e-4f * pdf))
                fail_msg("pdf %g of the sample, %g of its direction", pdf, q);
        }
        double ct = sp__v3_dot(d, axis);
        double phi = atan2(sp__v3_dot(d, fr.b), sp__v3_dot(d, fr.t));
        if (phi < 0)
            phi += 2 * PI_D;
        int i = (int)((ct - ctmax) / (1 - ctmax) * NC);
        int j = (int)(phi / (2 * PI_D) * NP);
        i = i < 0 ? 0 : i >= NC ? NC - 1 : i;
        j = j < 0 ? 0 : j >= NP ? NP - 1 : j;
        count[i][j] += 1;
    }
    for (int i = 0; i < NC; i++)
        for (int j = 0; j < NP; j++) {
            double got = count[i][j] / N;
            /* 4.5 binomial sigmas (about 1.5 % of a cell) and the
             * quadrature's error */
            double sigma = sqrt(expect[i][j] * (1 - expect[i][j]) / N);
            if (!(fabs(got - expect[i][j]) <= 4.5 * sigma + 1e-3 * expect[i][j]))
                fail_msg("D %g r %g cell (%d, %d): %.6f of the samples, the pdf gives %.6f",
                         dist, radius, i, j, got, expect[i][j]);
        }
    built_free(&b);
}

static void test_density(void **state)
{
    (void)state;
    check_density(1.5, 0.5);  /* the ctest's light */
    check_density(0.55, 0.5); /* near: a wide cone */
    check_density(0.3, 0.5);  /* within the radius */
}

/* The estimate of the irradiance on a receiver at distance dist from the
 * centre, its normal tilted by beta from the axis, against the closed form. */
static void check_irradiance(double dist, double radius, double beta_deg)
{
    built b;
    const double power = 250;
    const sp__rlight *l = build_point(&b, -0.4, 0.7, 2.0, power, radius);
    /* Blender's radiance of the disc: P / (4 pi) / (pi r^2) */
    double L = power / (4 * PI_D) / (PI_D * radius * radius);
    if (!(fabs(l->intensity * l->inv_disc_area - L) <= 1e-5 * L))
        fail_msg("radiance %g, want %g", l->intensity * l->inv_disc_area, L);
    sp__v3 axis = sp__v3_normalize(v3(-0.2, 0.5, 0.8));
    sp__v3 p = sp__v3_sub(l->position, sp__v3_scale(axis, (float)dist));
    sp__frame fr = sp__frame_from_normal(axis);
    double beta = beta_deg * PI_D / 180;
    sp__v3 n = sp__v3_normalize(sp__frame_to_world(&fr, v3(sin(beta), 0, cos(beta))));
    enum { S = 512 };
    double sum = 0;
    for (int a = 0; a < S; a++)
        for (int c = 0; c < S; c++) {
            sp__v3 d;
            float t, pdf;
            assert_true(sp__point_disc_sample(l, p, (float)((a + 0.5) / S),
                                              (float)((c + 0.5) / S), &d, &t, &pdf));
            double cn = sp__v3_dot(n, d);
            if (cn > 0)
                sum += l->intensity * l->inv_disc_area * cn / pdf;
        }
    double E = sum / ((double)S * S);
    double want = L * PI_D * radius * radius / (dist * dist + radius * radius) * cos(beta);
    if (!(fabs(E - want) <= 5e-4 * want))
        fail_msg("D %g r %g beta %g: irradiance %.6g, the uniform disc gives %.6g (%+.3f %%)",
                 dist, radius, beta_deg, E, want, 100 * (E / want - 1));
    built_free(&b);
}

static void test_irradiance(void **state)
{
    (void)state;
    check_irradiance(1.5, 0.5, 0);
    check_irradiance(1.5, 0.5, 55);  /* 55 + 18.4 degrees: above the horizon */
    check_irradiance(0.6, 0.5, 0);   /* near: a point would give 69 % more */
    check_irradiance(0.6, 0.5, 30);
    check_irradiance(0.3, 0.5, 0);   /* within the radius, the disc still faces p */
    check_irradiance(0.3, 0.5, 25);  /* 25 + 59 degrees */
    check_irradiance(20, 0.05, 70);  /* far: the point's I cos / D^2 */
}

static void test_edges(void **state)
{
    (void)state;
    built b;
    const sp__rlight *l = build_point(&b, 1, 2, 3, 100, 0.25);
    sp__v3 d;
    float t, pdf;
    /* at the centre: no disc */
    assert_false(sp__point_disc_sample(l, l->position, 0.3f, 0.6f, &d, &t, &pdf));
    assert_true(sp__point_disc_pdf(l, l->position, v3(0, 0, 1), 1) == 0);
    assert_false(sp__point_disc_hit(l, l->position, v3(0, 0, 1), INFINITY, &t));
    sp__v3 p = v3(1, 2, 1); /* 2 below the centre */
    /* straight up: the centre at 2 */
    assert_true(sp__point_disc_hit(l, p, v3(0, 0, 1), INFINITY, &t));
    assert_true(fabsf(t - 2) < 1e-6f);
    assert_false(sp__point_disc_hit(l, p, v3(0, 0, 1), 1.9f, &t)); /* stops short */
    assert_false(sp__point_disc_hit(l, p, v3(0, 0, -1), INFINITY, &t)); /* away */
    assert_false(sp__point_disc_hit(l, p, v3(1, 0, 0), INFINITY, &t)); /* along the plane */
    assert_true(sp__point_disc_pdf(l, p, v3(1, 0, 0), 1) == 0);
    /* just inside and just outside the rim */
    sp__v3 in = sp__v3_normalize(v3(0.249, 0, 2)), out = sp__v3_normalize(v3(0.251, 0, 2));
    assert_true(sp__point_disc_hit(l, p, in, INFINITY, &t));
    assert_false(sp__point_disc_hit(l, p, out, INFINITY, &t));
    /* on the axis the density is D^2 / (pi r^2) */
    float q = sp__point_disc_pdf(l, p, v3(0, 0, 1), 2);
    assert_true(fabsf(q - (float)(4 / (PI_D * 0.0625))) < 1e-4f * q);
    /* within the radius: the disc faces the point from below as well */
    sp__v3 inside = v3(1, 2, 3.1);
    assert_true(sp__point_disc_hit(l, inside, v3(0, 0, -1), INFINITY, &t));
    assert_true(fabsf(t - 0.1f) < 1e-5f);
    assert_true(sp__point_disc_sample(l, inside, 0.9f, 0.2f, &d, &t, &pdf));
    assert_true(d.z < 0 && pdf > 0);
    built_free(&b);
    /* radius 0: a point, no disc */
    const sp__rlight *z = build_point(&b, 1, 2, 3, 100, 0);
    assert_false(sp__point_disc_sample(z, p, 0.5f, 0.5f, &d, &t, &pdf));
    assert_false(sp__point_disc_hit(z, p, v3(0, 0, 1), INFINITY, &t));
    built_free(&b);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_density),
        cmocka_unit_test(test_irradiance),
        cmocka_unit_test(test_edges),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
