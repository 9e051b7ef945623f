/* test_distribution.c - the mappings of native/src/dataset/distribution.h. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/distribution.h"
#include "synthpipe/sequence.h"

#define TWO_M33 1.16415321826934814453125e-10 /* 2^-33 */

static double *dup_doubles(const double *v, size_t n)
{
    double *r = malloc(n * sizeof *r);
    assert_non_null(r);
    memcpy(r, v, n * sizeof *r);
    return r;
}

static void assert_close(double a, double b, double tol)
{
    if (!(fabs(a - b) <= tol))
        fail_msg("%.17g != %.17g (tolerance %g)", a, b, tol);
}

static void assert_prepared(sp__dist *d)
{
    const char *why = NULL;
    if (sp__dist_prepare(d, &why) != 0)
        fail_msg("prepare failed: %s", why ? why : "(no reason)");
}

static void test_uniform(void **state)
{
    (void)state;
    sp__dist d = {.kind = SP__DIST_UNIFORM, .min = -2.0, .max = 6.0};
    assert_prepared(&d);
    assert_true(sp__dist_map(&d, 0.0) == -2.0);
    assert_true(sp__dist_map(&d, 0.5) == 2.0);
    assert_true(sp__dist_map(&d, 0.25) == 0.0);
    double top = sp__dist_map(&d, 1.0 - ldexp(1.0, -32));
    assert_true(top < 6.0 && top > 6.0 - 1e-8);
    /* out-of-range u is clamped, never beyond the bounds */
    assert_true(sp__dist_map(&d, 1.0) <= 6.0);
    assert_true(sp__dist_map(&d, -1.0) == -2.0);
    assert_true(sp__dist_map(&d, NAN) == -2.0);
    /* degenerate range */
    sp__dist c = {.kind = SP__DIST_UNIFORM, .min = 3.0, .max = 3.0};
    assert_prepared(&c);
    assert_true(sp__dist_map(&c, 0.7) == 3.0);
    assert_int_equal(sp__dist_index(&d, 0.3), 0);
}

static void test_loguniform(void **state)
{
    (void)state;
    sp__dist d = {.kind = SP__DIST_LOGUNIFORM, .min = 0.01, .max = 100.0};
    assert_prepared(&d);
    assert_close(sp__dist_map(&d, 0.0), 0.01, 1e-17);
    assert_close(sp__dist_map(&d, 0.5), sqrt(0.01 * 100.0), 1e-13);
    assert_close(sp__dist_map(&d, 0.25), 0.1, 1e-15);
    assert_true(sp__dist_map(&d, 1.0) <= 100.0);
    double prev = 0.0;
    for (int i = 0; i < 1000; i++) {
        double v = sp__dist_map(&d, i / 1000.0);
        assert_true(v >= 0.01 && v <= 100.0);
        assert_true(v > prev);
        prev = v;
    }
    sp__dist e = {.kind = SP__DIST_LOGUNIFORM, .min = 2.0, .max = 8.0};
    assert_prepared(&e);
    assert_close(sp__dist_map(&e, 0.5), 4.0, 1e-14);
}

static void test_inverse_normal(void **state)
{
    (void)state;
    assert_true(sp__inverse_normal_cdf(0.5) == 0.0);
    assert_close(sp__inverse_normal_cdf(0.975), 1.959963984540054, 1e-12);
    assert_close(sp__inverse_normal_cdf(0.025), -1.959963984540054, 1e-12);
    /* references: scipy.special.ndtri */
    static const double ref[][2] = {
        {0.1, -1.2815515655446004},
        {1e-10, -6.361340902404056},
        {0.8413447460685429, 1.0},
        {TWO_M33, -6.3379577545537895},
        {0.3, -0.5244005127080409},
        {1e-300, -37.0470962993612},
        {0.999, 3.090232306167813},
    };
    for (size_t i = 0; i < sizeof ref / sizeof ref[0]; i++)
        assert_close(sp__inverse_normal_cdf(ref[i][0]), ref[i][1],
                     4e-15 * fabs(ref[i][1]));
    /* exactly antisymmetric (for p whose 1 - p is exact), monotone */
    double prev = -INFINITY;
    for (int i = 1; i < 2048; i++) {
        double p = i / 2048.0;
        double x = sp__inverse_normal_cdf(p);
        assert_true(x == -sp__inverse_normal_cdf(1.0 - p));
        assert_true(x > prev);
        prev = x;
    }
    /* clamped away from 0 and 1 */
    assert_true(isfinite(sp__inverse_normal_cdf(0.0)));
    assert_true(sp__inverse_normal_cdf(0.0) < -37.0);
    assert_true(isfinite(sp__inverse_normal_cdf(1.0)));
    assert_true(sp__inverse_normal_cdf(1.0) > 8.0);
    assert_true(isnan(sp__inverse_normal_cdf(NAN)));
}

static void test_normal(void **state)
{
    (void)state;
    sp__dist d = {.kind = SP__DIST_NORMAL, .mean = 10.0, .stddev = 2.0,
                  .min = -INFINITY, .max = INFINITY};
    assert_prepared(&d);
    assert_true(sp__dist_map(&d, 0.5) == 10.0);
    assert_close(sp__dist_map(&d, 0.975), 10.0 + 2.0 * 1.959963984540054, 1e-12);
    /* u = 0 is moved to 2^-33 */
    assert_close(sp__dist_map(&d, 0.0), 10.0 + 2.0 * -6.3379577545537895, 1e-12);
    assert_true(sp__dist_map(&d, 0.0) == sp__dist_map(&d, TWO_M33));
    assert_true(sp__dist_map(&d, 1.0 - TWO_M33 / 2) == sp__dist_map(&d, 1.0 - TWO_M33));
    assert_true(isfinite(sp__dist_map(&d, 1.0)));

    /* clamping into [min, max] */
    sp__dist c = {.kind = SP__DIST_NORMAL, .mean = 0.0, .stddev = 1.0,
                  .min = -1.0, .max = 0.5};
    assert_prepared(&c);
    assert_true(sp__dist_map(&c, 0.01) == -1.0);
    assert_true(sp__dist_map(&c, 0.99) == 0.5);
    assert_close(sp__dist_map(&c, 0.6), 0.25334710313579978, 1e-14);
    assert_true(sp__dist_map(&c, 0.5) == 0.0);

    /* stddev 0 is allowed: always the mean */
    sp__dist z = {.kind = SP__DIST_NORMAL, .mean = 3.0, .stddev = 0.0,
                  .min = -INFINITY, .max = INFINITY};
    assert_prepared(&z);
    assert_true(sp__dist_map(&z, 0.123) == 3.0);

    /* the sample mean and deviation over a Sobol sweep */
    sp_sequence *seq;
    assert_int_equal(sp_sequence_new(SP_SEQUENCE_SOBOL, 1, 0, &seq), SP_OK);
    double s1 = 0, s2 = 0;
    const int n = 1 << 14;
    for (int i = 0; i < n; i++) {
        double u, v;
        assert_int_equal(sp_sequence_next(seq, &u), SP_OK);
        v = sp__dist_map(&d, u);
        s1 += v;
        s2 += (v - 10.0) * (v - 10.0);
    }
    assert_close(s1 / n, 10.0, 1e-3);
    assert_close(sqrt(s2 / n), 2.0, 1e-2);
    sp_sequence_free(seq);
}

static void test_choice(void **state)
{
    (void)state;
    static const double vals[] = {5.0, -1.0, 7.5, 100.0};
    for (size_t n = 1; n <= 4; n++) {
        sp__dist d = {.kind = SP__DIST_CHOICE, .values = dup_doubles(vals, n), .n = n};
        assert_prepared(&d);
        sp_sequence *seq;
        assert_int_equal(sp_sequence_new(SP_SEQUENCE_SOBOL, 2, 0, &seq), SP_OK);
        size_t count[2][4] = {{0}};
        const int N = 1 << 12;
        for (int i = 0; i < N; i++) {
            double u[2];
            assert_int_equal(sp_sequence_next(seq, u), SP_OK);
            for (int dim = 0; dim < 2; dim++) {
                size_t k = sp__dist_index(&d, u[dim]);
                assert_true(k < n);
                assert_true(sp__dist_map(&d, u[dim]) == vals[k]);
                assert_int_equal(k, sp__choose_index(u[dim], n));
                count[dim][k]++;
            }
        }
        /* evenly: N/n, exactly when n divides N, within 1 otherwise */
        for (int dim = 0; dim < 2; dim++)
            for (size_t k = 0; k < n; k++) {
                double diff = fabs((double)count[dim][k] - (double)N / (double)n);
                assert_true(diff <= 1.0);
                if (N % n == 0)
                    assert_int_equal(count[dim][k], N / n);
            }
        sp_sequence_free(seq);
        sp__dist_free(&d);
    }
    assert_int_equal(sp__choose_index(0.0, 3), 0);
    assert_int_equal(sp__choose_index(1.0 / 3.0, 3), 1);
    assert_int_equal(sp__choose_index(0.999999, 3), 2);
    assert_int_equal(sp__choose_index(1.0, 3), 2);
    assert_int_equal(sp__choose_index(5.0, 3), 2);
    assert_int_equal(sp__choose_index(-0.5, 3), 0);
    assert_int_equal(sp__choose_index(NAN, 3), 0);
    assert_int_equal(sp__choose_index(0.7, 1), 0);
}

static void check_tabular_frequencies(sp_sequence_kind kind, double tol)
{
    static const double vals[] = {10, 20, 30, 40, 50};
    static const double w[] = {1, 2, 3, 4, 0.5};
    sp__dist d = {.kind = SP__DIST_TABULAR, .values = dup_doubles(vals, 5),
                  .weights = dup_doubles(w, 5), .n = 5};
    assert_prepared(&d);
    assert_true(d.cdf[4] == 1.0);
    sp_sequence *seq;
    assert_int_equal(sp_sequence_new(kind, 1, 2024, &seq), SP_OK);
    size_t count[5] = {0};
    const int N = 100000;
    for (int i = 0; i < N; i++) {
        double u;
        assert_int_equal(sp_sequence_next(seq, &u), SP_OK);
        size_t k = sp__dist_index(&d, u);
        assert_true(k < 5);
        assert_true(sp__dist_map(&d, u) == vals[k]);
        count[k]++;
    }
    for (int k = 0; k < 5; k++)
        assert_close((double)count[k] / N, w[k] / 10.5, tol);
    sp_sequence_free(seq);
    sp__dist_free(&d);
}

static void test_tabular(void **state)
{
    (void)state;
    /* within 1% (absolute frequency); Sobol does far better */
    check_tabular_frequencies(SP_SEQUENCE_SOBOL, 1e-4);
    check_tabular_frequencies(SP_SEQUENCE_RANDOM, 0.01);
    check_tabular_frequencies(SP_SEQUENCE_SOBOL_OWEN, 1e-3);

    /* zero weights, leading, inner and trailing, are never chosen */
    static const double vals[] = {1, 2, 3, 4, 5, 6};
    static const double w[] = {0, 1, 0, 2, 0, 0};
    sp__dist d = {.kind = SP__DIST_TABULAR, .values = dup_doubles(vals, 6),
                  .weights = dup_doubles(w, 6), .n = 6};
    assert_prepared(&d);
    assert_true(d.cdf[0] == 0.0);
    assert_close(d.cdf[1], 1.0 / 3.0, 1e-16);
    assert_true(d.cdf[3] == 1.0 && d.cdf[4] == 1.0 && d.cdf[5] == 1.0);
    for (int i = 0; i <= 4096; i++) {
        double u = i / 4096.0;
        double v = sp__dist_map(&d, u);
        assert_true(v == 2.0 || v == 4.0);
    }
    assert_true(sp__dist_map(&d, 0.0) == 2.0);
    assert_true(sp__dist_map(&d, 1.0 - ldexp(1.0, -53)) == 4.0);
    assert_true(sp__dist_map(&d, 1.0) == 4.0);
    /* preparing again replaces the cdf (no leak) */
    assert_prepared(&d);
    sp__dist_free(&d);

    /* sp__choose_weighted: first i with u < cdf[i] */
    static const double cdf[] = {0.25, 0.5, 0.5, 1.0};
    assert_int_equal(sp__choose_weighted(0.0, cdf, 4), 0);
    assert_int_equal(sp__choose_weighted(0.2499, cdf, 4), 0);
    assert_int_equal(sp__choose_weighted(0.25, cdf, 4), 1);
    assert_int_equal(sp__choose_weighted(0.5, cdf, 4), 3);
    assert_int_equal(sp__choose_weighted(0.99, cdf, 4), 3);
    assert_int_equal(sp__choose_weighted(1.5, cdf, 4), 3);
    assert_int_equal(sp__choose_weighted(-1.0, cdf, 4), 0);
    static const double cdf1[] = {1.0};
    assert_int_equal(sp__choose_weighted(0.7, cdf1, 1), 0);
}

static void test_fixed(void **state)
{
    (void)state;
    sp__dist d = {.kind = SP__DIST_FIXED, .value = 42.5};
    assert_prepared(&d);
    assert_true(sp__dist_map(&d, 0.0) == 42.5);
    assert_true(sp__dist_map(&d, 0.9) == 42.5);
    assert_true(sp__dist_map(&d, NAN) == 42.5);
}

static void expect_rejected(sp__dist d, const char *what)
{
    const char *why = NULL;
    if (sp__dist_prepare(&d, &why) != -1)
        fail_msg("%s: accepted", what);
    assert_non_null(why);
    assert_true(strlen(why) > 0);
    assert_null(d.cdf);
    assert_int_equal(sp__dist_prepare(&d, NULL), -1); /* why may be NULL */
}

static void test_prepare_rejects(void **state)
{
    (void)state;
    double vals[3] = {1, 2, 3};
    double neg[3] = {1, -1, 2};
    double zero[3] = {0, 0, 0};
    double inf[3] = {1, INFINITY, 2};
    double nan3[3] = {1, NAN, 2};
    expect_rejected((sp__dist){.kind = SP__DIST_UNIFORM, .min = 2, .max = 1}, "uniform min>max");
    expect_rejected((sp__dist){.kind = SP__DIST_UNIFORM, .min = 0, .max = INFINITY}, "uniform inf");
    expect_rejected((sp__dist){.kind = SP__DIST_UNIFORM, .min = NAN, .max = 1}, "uniform nan");
    expect_rejected((sp__dist){.kind = SP__DIST_UNIFORM, .min = -1e308, .max = 1e308}, "uniform range");
    expect_rejected((sp__dist){.kind = SP__DIST_LOGUNIFORM, .min = 0, .max = 1}, "loguniform min=0");
    expect_rejected((sp__dist){.kind = SP__DIST_LOGUNIFORM, .min = -1, .max = 1}, "loguniform min<0");
    expect_rejected((sp__dist){.kind = SP__DIST_LOGUNIFORM, .min = 3, .max = 2}, "loguniform min>max");
    expect_rejected((sp__dist){.kind = SP__DIST_NORMAL, .mean = 0, .stddev = -1,
                               .min = -INFINITY, .max = INFINITY}, "normal stddev<0");
    expect_rejected((sp__dist){.kind = SP__DIST_NORMAL, .mean = 0, .stddev = NAN,
                               .min = -INFINITY, .max = INFINITY}, "normal stddev nan");
    expect_rejected((sp__dist){.kind = SP__DIST_NORMAL, .mean = INFINITY, .stddev = 1,
                               .min = -INFINITY, .max = INFINITY}, "normal mean inf");
    expect_rejected((sp__dist){.kind = SP__DIST_NORMAL, .mean = 0, .stddev = 1,
                               .min = 1, .max = -1}, "normal min>max");
    expect_rejected((sp__dist){.kind = SP__DIST_CHOICE, .values = NULL, .n = 0}, "choice empty");
    expect_rejected((sp__dist){.kind = SP__DIST_CHOICE, .values = vals, .n = 0}, "choice n=0");
    expect_rejected((sp__dist){.kind = SP__DIST_CHOICE, .values = inf, .n = 3}, "choice inf");
    expect_rejected((sp__dist){.kind = SP__DIST_TABULAR, .values = NULL, .weights = NULL, .n = 0},
                    "tabular empty");
    expect_rejected((sp__dist){.kind = SP__DIST_TABULAR, .values = vals, .weights = NULL, .n = 3},
                    "tabular no weights");
    expect_rejected((sp__dist){.kind = SP__DIST_TABULAR, .values = vals, .weights = neg, .n = 3},
                    "tabular negative weight");
    expect_rejected((sp__dist){.kind = SP__DIST_TABULAR, .values = vals, .weights = zero, .n = 3},
                    "tabular all zero");
    expect_rejected((sp__dist){.kind = SP__DIST_TABULAR, .values = vals, .weights = nan3, .n = 3},
                    "tabular nan weight");
    expect_rejected((sp__dist){.kind = SP__DIST_TABULAR, .values = nan3, .weights = vals, .n = 3},
                    "tabular nan value");
    expect_rejected((sp__dist){.kind = SP__DIST_FIXED, .value = NAN}, "fixed nan");
    expect_rejected((sp__dist){.kind = (sp__dist_kind)99}, "unknown kind");

    const char *why = NULL;
    sp__dist z = {.kind = SP__DIST_TABULAR, .values = vals, .weights = zero, .n = 3};
    assert_int_equal(sp__dist_prepare(&z, &why), -1);
    assert_string_equal(why, "weights must not all be zero");
    sp__dist s = {.kind = SP__DIST_NORMAL, .stddev = -1};
    assert_int_equal(sp__dist_prepare(&s, &why), -1);
    assert_string_equal(why, "stddev must not be negative");
    assert_int_equal(sp__dist_prepare(NULL, &why), -1);
}

static void test_copy_free(void **state)
{
    (void)state;
    static const double vals[] = {1, 2, 3};
    static const double w[] = {3, 2, 1};
    sp__dist a = {.kind = SP__DIST_TABULAR, .values = dup_doubles(vals, 3),
                  .weights = dup_doubles(w, 3), .n = 3};
    assert_prepared(&a);
    sp__dist b;
    assert_int_equal(sp__dist_copy(&b, &a), SP_OK);
    assert_true(b.values != a.values && b.weights != a.weights && b.cdf != a.cdf);
    assert_memory_equal(b.cdf, a.cdf, 3 * sizeof(double));
    assert_int_equal(b.kind, a.kind);
    sp__dist_free(&a);
    for (int i = 0; i < 100; i++) {
        double u = i / 100.0;
        size_t k = u < 0.5 ? 0 : (u < 5.0 / 6.0 ? 1 : 2);
        assert_int_equal(sp__dist_index(&b, u), k);
    }
    sp__dist_free(&b);
    assert_null(b.values);
    sp__dist_free(&b); /* twice is harmless */
    sp__dist_free(NULL);

    sp__dist c = {.kind = SP__DIST_UNIFORM, .min = 1, .max = 2}, e;
    assert_int_equal(sp__dist_copy(&e, &c), SP_OK);
    assert_null(e.values);
    assert_true(e.min == 1 && e.max == 2);
    assert_int_equal(sp__dist_copy(NULL, &c), SP_ERROR_INVALID_ARGUMENT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_uniform),
        cmocka_unit_test(test_loguniform),
        cmocka_unit_test(test_inverse_normal),
        cmocka_unit_test(test_normal),
        cmocka_unit_test(test_choice),
        cmocka_unit_test(test_tabular),
        cmocka_unit_test(test_fixed),
        cmocka_unit_test(test_prepare_rejects),
        cmocka_unit_test(test_copy_free),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
