/*
 * test_tex_procedural.c - the procedural texture nodes (render/shader/tex_procedural.h)
 * without Blender: the enum parsers (every Blender identifier, unknown ones refused),
 * values measured in Blender 3.4 at a few points (the full agreement is tex_nodes_blender,
 * tests/tex_nodes.py), NULL outputs skip work without changing the others, documented
 * ranges, purity, and robustness at non-finite and huge inputs (no traps, no undefined
 * behaviour under the sanitizers).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "render/shader/hash.h"
#include "render/shader/tex_procedural.h"

typedef int (*parse_fn)(const char *, int *);

static void check_parse(parse_fn f, const char *const *ids, const int *values, int n)
{
    for (int i = 0; i < n; i++) {
        int v = -12345;
        assert_int_equal(f(ids[i], &v), 0);
        assert_int_equal(v, values[i]);
    }
    int v = -12345;
    assert_int_equal(f("NOT_AN_IDENTIFIER", &v), -1);
    assert_int_equal(f("", &v), -1);
    assert_int_equal(f(NULL, &v), -1);
    assert_int_equal(v, -12345);
    /* identifiers are case-sensitive, as Blender's */
    char lower[64];
    snprintf(lower, sizeof lower, "%s", ids[0]);
    for (char *p = lower; *p; p++)
        if (*p >= 'A' && *p <= 'Z')
            *p = (char)(*p - 'A' + 'a');
    if (strcmp(lower, ids[0]) != 0)
        assert_int_equal(f(lower, &v), -1);
}

static void parsers(void **state)
{
    (void)state;
    static const char *const dims[] = {"1D", "2D", "3D", "4D"};
    static const int dimv[] = {1, 2, 3, 4};
    check_parse(sp__svm_noise_dimensions_parse, dims, dimv, 4);
    check_parse(sp__svm_white_noise_dimensions_parse, dims, dimv, 4);
    check_parse(sp__svm_voronoi_dimensions_parse, dims, dimv, 4);
    check_parse(sp__svm_musgrave_dimensions_parse, dims, dimv, 4);

    static const char *const feat[] = {"F1", "F2", "SMOOTH_F1", "DISTANCE_TO_EDGE",
                                       "N_SPHERE_RADIUS"};
    static const int featv[] = {SP__SVM_VORONOI_F1, SP__SVM_VORONOI_F2, SP__SVM_VORONOI_SMOOTH_F1,
                                SP__SVM_VORONOI_DISTANCE_TO_EDGE,
                                SP__SVM_VORONOI_N_SPHERE_RADIUS};
    check_parse(sp__svm_voronoi_feature_parse, feat, featv, 5);
    static const char *const dist[] = {"EUCLIDEAN", "MANHATTAN", "CHEBYCHEV", "MINKOWSKI"};
    static const int distv[] = {SP__SVM_VORONOI_EUCLIDEAN, SP__SVM_VORONOI_MANHATTAN,
                                SP__SVM_VORONOI_CHEBYCHEV, SP__SVM_VORONOI_MINKOWSKI};
    check_parse(sp__svm_voronoi_distance_parse, dist, distv, 4);
    static const char *const mus[] = {"MULTIFRACTAL", "FBM", "HYBRID_MULTIFRACTAL",
                                      "RIDGED_MULTIFRACTAL", "HETERO_TERRAIN"};
    static const int musv[] = {SP__SVM_MUSGRAVE_MULTIFRACTAL, SP__SVM_MUSGRAVE_FBM,
                               SP__SVM_MUSGRAVE_HYBRID_MULTIFRACTAL,
                               SP__SVM_MUSGRAVE_RIDGED_MULTIFRACTAL,
                               SP__SVM_MUSGRAVE_HETERO_TERRAIN};
    check_parse(sp__svm_musgrave_type_parse, mus, musv, 5);
    static const char *const wt[] = {"BANDS", "RINGS"};
    static const int wtv[] = {SP__SVM_WAVE_BANDS, SP__SVM_WAVE_RINGS};
    check_parse(sp__svm_wave_type_parse, wt, wtv, 2);
    static const char *const bd[] = {"X", "Y", "Z", "DIAGONAL"};
    static const int bdv[] = {SP__SVM_WAVE_BANDS_X, SP__SVM_WAVE_BANDS_Y, SP__SVM_WAVE_BANDS_Z,
                              SP__SVM_WAVE_BANDS_DIAGONAL};
    check_parse(sp__svm_wave_bands_direction_parse, bd, bdv, 4);
    static const char *const rd[] = {"X", "Y", "Z", "SPHERICAL"};
    static const int rdv[] = {SP__SVM_WAVE_RINGS_X, SP__SVM_WAVE_RINGS_Y, SP__SVM_WAVE_RINGS_Z,
                              SP__SVM_WAVE_RINGS_SPHERICAL};
    check_parse(sp__svm_wave_rings_direction_parse, rd, rdv, 4);
    static const char *const wp[] = {"SIN", "SAW", "TRI"};
    static const int wpv[] = {SP__SVM_WAVE_SIN, SP__SVM_WAVE_SAW, SP__SVM_WAVE_TRI};
    check_parse(sp__svm_wave_profile_parse, wp, wpv, 3);
    static const char *const gt[] = {"LINEAR", "QUADRATIC", "EASING", "DIAGONAL", "RADIAL",
                                     "QUADRATIC_SPHERE", "SPHERICAL"};
    static const int gtv[] = {SP__SVM_GRADIENT_LINEAR, SP__SVM_GRADIENT_QUADRATIC,
                              SP__SVM_GRADIENT_EASING, SP__SVM_GRADIENT_DIAGONAL,
                              SP__SVM_GRADIENT_RADIAL, SP__SVM_GRADIENT_QUADRATIC_SPHERE,
                              SP__SVM_GRADIENT_SPHERICAL};
    check_parse(sp__svm_gradient_type_parse, gt, gtv, 7);
}

/* Values Blender 3.4 (Cycles, CPU) rendered through tests/blender/node_oracle.py at the
 * point (0.1, 0.2, 0.3, 0.4) and (3, 4, 5, 6): the white noise hashes are exact, the noise
 * within float rounding. */
static void blender_values(void **state)
{
    (void)state;
    float v, c[3];
    const float p0[3] = {0.1f, 0.2f, 0.3f}, p1[3] = {3, 4, 5};
    sp__svm_tex_white_noise(SP__SVM_DIM_4D, p0, 0.4f, &v, c);
    assert_true(v == 0.7419682f);
    assert_true(c[0] == 0.7419682f && c[1] == 0.48118424f && c[2] == 0.9910846f);
    sp__svm_tex_white_noise(SP__SVM_DIM_4D, p1, 6.0f, &v, c);
    assert_true(v == 0.7369295f);
    assert_true(c[0] == 0.7369295f && c[1] == 0.3647908f && c[2] == 0.5997121f);

    /* Noise 3D, Scale 2, Detail 2.5, Roughness 0.6, Distortion 0.3 */
    sp__svm_tex_noise(SP__SVM_DIM_3D, p0, 0.4f, 2.0f, 2.5f, 0.6f, 0.3f, &v, c);
    assert_float_equal(v, 0.49865055f, 1e-5);
    assert_float_equal(c[1], 0.6481334f, 1e-5);
    assert_float_equal(c[2], 0.55182827f, 1e-5);
    sp__svm_tex_noise(SP__SVM_DIM_3D, p1, 6.0f, 2.0f, 2.5f, 0.6f, 0.3f, &v, c);
    assert_float_equal(v, 0.3920685f, 1e-5);
    assert_float_equal(c[1], 0.44880897f, 1e-5);
    assert_float_equal(c[2], 0.6296976f, 1e-5);
}

/* A deterministic scatter over [-r, r)^4. */
static void point(uint32_t i, float r, float p[4])
{
    for (uint32_t k = 0; k < 4; k++)
        p[k] = (sp__hash_uint2_to_float(i, k) * 2.0f - 1.0f) * r;
}

static int same(float a, float b) { return a == b || (isnan(a) && isnan(b)); }

static void null_outputs_and_purity(void **state)
{
    (void)state;
    for (uint32_t i = 0; i < 400; i++) {
        float p[4];
        point(i, i < 200 ? 5.0f : 3000.0f, p);
        for (int dims = 1; dims <= 4; dims++) {
            float f1, c1[3], f2, c2[3];
            sp__svm_tex_noise(dims, p, p[3], 1.7f, 3.5f, 0.6f, 0.4f, &f1, c1);
            sp__svm_tex_noise(dims, p, p[3], 1.7f, 3.5f, 0.6f, 0.4f, &f2, NULL);
            assert_true(same(f1, f2));
            sp__svm_tex_noise(dims, p, p[3], 1.7f, 3.5f, 0.6f, 0.4f, NULL, c2);
            assert_true(same(c1[0], c2[0]) && same(c1[1], c2[1]) && same(c1[2], c2[2]));

            for (int feat = 0; feat <= SP__SVM_VORONOI_N_SPHERE_RADIUS; feat++)
                for (int m = 0; m <= SP__SVM_VORONOI_MINKOWSKI; m++) {
                    float d1, col1[3], pos1[3], w1, r1, d2, col2[3], pos2[3], w2, r2;
                    sp__svm_tex_voronoi(dims, feat, m, p, p[3], 2.5f, 0.7f, 1.5f, 0.9f, &d1,
                                        col1, pos1, &w1, &r1);
                    sp__svm_tex_voronoi(dims, feat, m, p, p[3], 2.5f, 0.7f, 1.5f, 0.9f, &d2,
                                        NULL, NULL, NULL, NULL);
                    assert_true(same(d1, d2));
                    sp__svm_tex_voronoi(dims, feat, m, p, p[3], 2.5f, 0.7f, 1.5f, 0.9f, NULL,
                                        col2, pos2, &w2, &r2);
                    for (int k = 0; k < 3; k++)
                        assert_true(same(col1[k], col2[k]) && same(pos1[k], pos2[k]));
                    assert_true(same(w1, w2) && same(r1, r2));
                    /* outputs a feature does not produce are 0 */
                    if (feat == SP__SVM_VORONOI_N_SPHERE_RADIUS)
                        assert_true(d1 == 0.0f && col1[0] == 0.0f && pos1[0] == 0.0f &&
                                    w1 == 0.0f);
                    else
                        assert_true(r1 == 0.0f);
                    if (dims == 1)
                        assert_true(pos1[0] == 0.0f && pos1[1] == 0.0f && pos1[2] == 0.0f);
                    if (dims == 2 || dims == 3)
                        assert_true(w1 == 0.0f);
                    if (dims == 2)
                        assert_true(pos1[2] == 0.0f);
                }
        }
    }
}

static void ranges(void **state)
{
    (void)state;
    const float c1[3] = {0.9f, 0.1f, 0.3f}, c2[3] = {0.2f, 0.7f, 0.4f};
    const float mortar[3] = {0, 0, 1};
    for (uint32_t i = 0; i < 4000; i++) {
        float p[4], v, c[3];
        point(i, i < 2000 ? 4.0f : 500.0f, p);
        for (int d = 1; d <= 4; d++) {
            sp__svm_tex_white_noise(d, p, p[3], &v, c);
            assert_true(v >= 0.0f && v <= 1.0f);
            for (int k = 0; k < 3; k++)
                assert_true(c[k] >= 0.0f && c[k] <= 1.0f);
            /* Blender's noise stays within about [0, 1] (Fac), not exactly */
            sp__svm_tex_noise(d, p, p[3], 3.0f, 2.0f, 0.5f, 0.0f, &v, NULL);
            assert_true(v > -0.1f && v < 1.1f);
        }
        for (int t = 0; t <= SP__SVM_GRADIENT_SPHERICAL; t++) {
            sp__svm_tex_gradient(t, p, c, &v);
            assert_true(v >= 0.0f && v <= 1.0f && c[0] == v && c[1] == v && c[2] == v);
        }
        sp__svm_tex_checker(p, c1, c2, 3.0f, c, &v);
        assert_true(v == 0.0f || v == 1.0f);
        assert_memory_equal(c, v == 1.0f ? c1 : c2, sizeof c);
        sp__svm_tex_brick(0.5f, 2, 1.0f, 2, p, c1, c2, mortar, 5.0f, 0.02f, 0.1f, 0.0f, 0.5f,
                          0.25f, c, &v);
        assert_true(v >= 0.0f && v <= 1.0f);
        sp__svm_tex_wave(SP__SVM_WAVE_RINGS, 0, SP__SVM_WAVE_RINGS_SPHERICAL, SP__SVM_WAVE_TRI, p,
                         2.0f, 3.0f, 2.0f, 1.0f, 0.5f, 0.0f, c, &v);
        assert_true(v >= 0.0f && v <= 1.0f && c[0] == v);
        sp__svm_tex_magic(4, p, 5.0f, 1.0f, c, &v);
        assert_float_equal(v, (c[0] + c[1] + c[2]) / 3.0f, 1e-6);
    }
}

/* Non-finite and huge inputs: every node returns (finite where Cycles makes it finite),
 * without traps or undefined behaviour (the sanitizer build runs this). */
static void non_finite_and_huge(void **state)
{
    (void)state;
    const float bad[] = {NAN, INFINITY, -INFINITY, 1e30f, -1e30f, 3e9f, -3e9f, 0.0f};
    const float c1[3] = {1, 0, 0}, c2[3] = {0, 1, 0}, mortar[3] = {0, 0, 1};
    for (size_t a = 0; a < sizeof bad / sizeof bad[0]; a++)
        for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
            float p[3] = {bad[a], bad[b], 0.5f}, w = bad[b], v, c[3], pos[3], wo, r;
            for (int d = 1; d <= 4; d++) {
                sp__svm_tex_noise(d, p, w, 1.0f, 2.5f, 0.5f, 0.0f, &v, c);
                assert_true(isfinite(v) && isfinite(c[1]) && isfinite(c[2]));
                for (int f = 0; f <= SP__SVM_VORONOI_N_SPHERE_RADIUS; f++)
                    sp__svm_tex_voronoi(d, f, SP__SVM_VORONOI_MINKOWSKI, p, w, 1.0f, 0.5f, 2.0f,
                                        1.0f, &v, c, pos, &wo, &r);
                for (int t = 0; t <= SP__SVM_MUSGRAVE_HETERO_TERRAIN; t++)
                    (void)sp__svm_tex_musgrave(d, t, p, w, 1.0f, 3.5f, 1.0f, 2.0f, 0.5f, 1.0f);
                sp__svm_tex_white_noise(d, p, w, &v, c);
            }
            sp__svm_tex_wave(SP__SVM_WAVE_BANDS, SP__SVM_WAVE_BANDS_DIAGONAL, 0, SP__SVM_WAVE_SAW,
                             p, 1.0f, 2.0f, 2.0f, 1.0f, 0.5f, 0.0f, c, &v);
            sp__svm_tex_magic(10, p, 1.0f, 2.0f, c, &v);
            sp__svm_tex_checker(p, c1, c2, 1.0f, c, &v);
            assert_true(v == 0.0f || v == 1.0f);
            sp__svm_tex_gradient(SP__SVM_GRADIENT_RADIAL, p, c, &v);
            /* degenerate bricks: zero sizes, frequencies that make C's % trap */
            sp__svm_tex_brick(0.5f, -1, 1.0f, -1, p, c1, c2, mortar, 1.0f, 0.02f, 0.1f, 0.0f,
                              0.0f, 0.0f, c, &v);
            sp__svm_tex_brick(0.5f, 2, 1.0f, 2, p, c1, c2, mortar, 1.0f, 0.02f, 0.1f, 0.0f, 0.5f,
                              0.25f, c, &v);
        }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(parsers),
        cmocka_unit_test(blender_values),
        cmocka_unit_test(null_outputs_and_purity),
        cmocka_unit_test(ranges),
        cmocka_unit_test(non_finite_and_huge),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
