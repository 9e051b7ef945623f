/* test_sequence.c - the sample sequences (synthpipe/sequence.h). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/sequence_internal.h"
#include "synthpipe/sequence.h"

#define TWO32 4294967296.0

static sp_sequence *make(sp_sequence_kind kind, uint32_t dims, uint64_t seed)
{
    sp_sequence *seq = NULL;
    assert_int_equal(sp_sequence_new(kind, dims, seed, &seq), SP_OK);
    assert_non_null(seq);
    assert_int_equal(sp_sequence_dimensions(seq), dims);
    return seq;
}

static void test_hash64(void **state)
{
    (void)state;
    /* splitmix64's first output for seed 0 is mix(0 + golden gamma) */
    assert_true(sp__hash64(UINT64_C(0x9e3779b97f4a7c15)) ==
                UINT64_C(0xe220a8397b1dcdaf));
    assert_true(sp__hash64(0) == 0);
    assert_true(sp__hash64(1) != sp__hash64(2));
}

static void test_first_points(void **state)
{
    (void)state;
    /* scipy.stats.qmc.Sobol(4, scramble=False).random(8): the Gray code
     * order (row 2 is the point of Gray code 3). */
    static const double expect[8][4] = {
        {0, 0, 0, 0},
        {0.5, 0.5, 0.5, 0.5},
        {0.75, 0.25, 0.25, 0.25},
        {0.25, 0.75, 0.75, 0.75},
        {0.375, 0.375, 0.625, 0.875},
        {0.875, 0.875, 0.125, 0.375},
        {0.625, 0.125, 0.875, 0.625},
        {0.125, 0.625, 0.375, 0.125},
    };
    sp_sequence *seq = make(SP_SEQUENCE_SOBOL, 4, 0);
    for (int i = 0; i < 8; i++) {
        double x[4], y[4];
        assert_int_equal(sp_sequence_point(seq, (uint64_t)i, x), SP_OK);
        assert_int_equal(sp_sequence_next(seq, y), SP_OK);
        for (int d = 0; d < 4; d++) {
            assert_true(x[d] == expect[i][d]);
            assert_true(y[d] == expect[i][d]);
        }
    }
    /* dimension 0 is van der Corput of the Gray code: index 2^k - 1 has
     * Gray code 2^(k-1), i.e. 2^-k */
    for (int k = 1; k <= 32; k++) {
        double x;
        assert_int_equal(sp_sequence_coordinate(seq, (UINT64_C(1) << k) - 1, 0, &x),
                         SP_OK);
        assert_true(x == ldexp(1.0, -k));
    }
    sp_sequence_free(seq);
}

/* Random access == iteration == coordinate, from a few starting indices. */
static void check_iteration(sp_sequence_kind kind, uint32_t dims, uint64_t seed)
{
    static const uint64_t starts[] = {
        0, 1, 7, 12345, (UINT64_C(1) << 30) - 17, (UINT64_C(1) << 31) - 3,
        UINT64_C(0xfffff000)};
    sp_sequence *seq = make(kind, dims, seed);
    uint32_t *a = malloc(dims * sizeof *a), *b = malloc(dims * sizeof *b);
    double *x = malloc(dims * sizeof *x), *y = malloc(dims * sizeof *y);
    assert_non_null(a);
    assert_non_null(b);
    assert_non_null(x);
    assert_non_null(y);
    for (size_t s = 0; s < sizeof starts / sizeof starts[0]; s++) {
        assert_int_equal(sp_sequence_seek(seq, starts[s]), SP_OK);
        for (uint64_t i = starts[s]; i < starts[s] + 1000; i++) {
            assert_int_equal(sp_sequence_point_u32(seq, i, a), SP_OK);
            if (i % 2) {
                assert_int_equal(sp_sequence_next_u32(seq, b), SP_OK);
                assert_memory_equal(a, b, dims * sizeof *a);
            } else {
                assert_int_equal(sp_sequence_next(seq, y), SP_OK);
                for (uint32_t d = 0; d < dims; d++)
                    assert_true(y[d] == a[d] / TWO32);
            }
            if (i % 97 == 0) {
                assert_int_equal(sp_sequence_point(seq, i, x), SP_OK);
                for (uint32_t d = 0; d < dims; d++) {
                    double c;
                    assert_true(x[d] == a[d] / TWO32);
                    assert_int_equal(sp_sequence_coordinate(seq, i, d, &c), SP_OK);
                    assert_true(c == x[d]);
                }
            }
        }
    }
    free(a);
    free(b);
    free(x);
    free(y);
    sp_sequence_free(seq);
}

static void test_iteration_matches_random_access(void **state)
{
    (void)state;
    check_iteration(SP_SEQUENCE_SOBOL, 8, 0);
    check_iteration(SP_SEQUENCE_SOBOL, 300, 0); /* > one 256 block */
    check_iteration(SP_SEQUENCE_SOBOL_OWEN, 8, 42);
    check_iteration(SP_SEQUENCE_SOBOL_OWEN, 300, 43);
    check_iteration(SP_SEQUENCE_RANDOM, 8, 42);
    check_iteration(SP_SEQUENCE_RANDOM, 300, 7);
}

static void test_end_of_sequence(void **state)
{
    (void)state;
    sp_sequence_kind kinds[] = {SP_SEQUENCE_SOBOL, SP_SEQUENCE_SOBOL_OWEN,
                                SP_SEQUENCE_RANDOM};
    for (int k = 0; k < 3; k++) {
        sp_sequence *seq = make(kinds[k], 3, 5);
        uint32_t a[3], b[3];
        double x[3];
        uint64_t last = UINT32_MAX;
        assert_int_equal(sp_sequence_seek(seq, last - 2), SP_OK);
        for (uint64_t i = last - 2; i <= last; i++) {
            assert_int_equal(sp_sequence_next_u32(seq, a), SP_OK);
            assert_int_equal(sp_sequence_point_u32(seq, i, b), SP_OK);
            assert_memory_equal(a, b, sizeof a);
        }
        assert_int_equal(sp_sequence_next_u32(seq, a), SP_ERROR_OUT_OF_RANGE);
        assert_int_equal(sp_sequence_next(seq, x), SP_ERROR_OUT_OF_RANGE);
        /* seeking back makes it usable again */
        assert_int_equal(sp_sequence_seek(seq, 0), SP_OK);
        assert_int_equal(sp_sequence_next_u32(seq, a), SP_OK);
        assert_int_equal(sp_sequence_point_u32(seq, 0, b), SP_OK);
        assert_memory_equal(a, b, sizeof a);
        sp_sequence_free(seq);
    }
}

/* Each coordinate of the first 2^k points has exactly one point in each
 * interval [j/2^k, (j+1)/2^k). */
static void check_stratified_1d(sp_sequence *seq, unsigned k)
{
    uint32_t dims = sp_sequence_dimensions(seq);
    uint32_t n = 1u << k;
    unsigned char *seen = calloc((size_t)dims * n, 1);
    uint32_t *p = malloc(dims * sizeof *p);
    assert_non_null(seen);
    assert_non_null(p);
    for (uint32_t i = 0; i < n; i++) {
        assert_int_equal(sp_sequence_point_u32(seq, i, p), SP_OK);
        for (uint32_t d = 0; d < dims; d++) {
            uint32_t cell = p[d] >> (32 - k);
            assert_int_equal(seen[(size_t)d * n + cell], 0);
            seen[(size_t)d * n + cell] = 1;
        }
    }
    free(seen);
    free(p);
}

/* Dimensions 0 and 1 of Sobol form a (0, k, 2)-net in base 2: every box
 * [a/2^k1, (a+1)/2^k1) x [b/2^k2, (b+1)/2^k2) with k1 + k2 = k holds
 * exactly one of the first 2^k points; Owen scrambling keeps that. */
static void check_net_2d(sp_sequence *seq, unsigned k)
{
    uint32_t n = 1u << k;
    uint32_t *pts = malloc((size_t)n * 2 * sizeof *pts);
    unsigned char *seen = malloc(n);
    assert_non_null(pts);
    assert_non_null(seen);
    uint32_t dims = sp_sequence_dimensions(seq);
    uint32_t *p = malloc(dims * sizeof *p);
    assert_non_null(p);
    for (uint32_t i = 0; i < n; i++) {
        assert_int_equal(sp_sequence_point_u32(seq, i, p), SP_OK);
        pts[2 * i] = p[0];
        pts[2 * i + 1] = p[1];
    }
    for (unsigned k1 = 0; k1 <= k; k1++) {
        unsigned k2 = k - k1;
        memset(seen, 0, n);
        for (uint32_t i = 0; i < n; i++) {
            uint32_t a = k1 ? pts[2 * i] >> (32 - k1) : 0;
            uint32_t b = k2 ? pts[2 * i + 1] >> (32 - k2) : 0;
            uint32_t cell = (a << k2) | b;
            assert_int_equal(seen[cell], 0);
            seen[cell] = 1;
        }
    }
    free(p);
    free(pts);
    free(seen);
}

static void test_stratification(void **state)
{
    (void)state;
    sp_sequence *plain = make(SP_SEQUENCE_SOBOL, 32, 0);
    check_stratified_1d(plain, 10);
    check_net_2d(plain, 10);
    sp_sequence_free(plain);
    for (uint64_t seed = 0; seed < 3; seed++) {
        sp_sequence *owen = make(SP_SEQUENCE_SOBOL_OWEN, 32, seed);
        check_stratified_1d(owen, 10);
        check_net_2d(owen, 10);
        sp_sequence_free(owen);
    }
}

static void test_owen(void **state)
{
    (void)state;
    enum { DIMS = 16, N = 256 };
    sp_sequence *a = make(SP_SEQUENCE_SOBOL_OWEN, DIMS, 1234);
    sp_sequence *b = make(SP_SEQUENCE_SOBOL_OWEN, DIMS, 1234);
    sp_sequence *c = make(SP_SEQUENCE_SOBOL_OWEN, DIMS, 1235);
    sp_sequence *plain = make(SP_SEQUENCE_SOBOL, DIMS, 0);
    uint32_t pa[DIMS], pb[DIMS], pc[DIMS], pp[DIMS];
    int differ_seed = 0, differ_plain = 0;
    for (uint64_t i = 0; i < N; i++) {
        assert_int_equal(sp_sequence_point_u32(a, i, pa), SP_OK);
        assert_int_equal(sp_sequence_point_u32(b, i, pb), SP_OK);
        assert_int_equal(sp_sequence_point_u32(c, i, pc), SP_OK);
        assert_int_equal(sp_sequence_point_u32(plain, i, pp), SP_OK);
        assert_memory_equal(pa, pb, sizeof pa);
        for (int d = 0; d < DIMS; d++) {
            differ_seed += pa[d] != pc[d];
            differ_plain += pa[d] != pp[d];
        }
    }
    /* almost every coordinate changes with the seed */
    assert_true(differ_seed > N * DIMS * 9 / 10);
    assert_true(differ_plain > N * DIMS * 9 / 10);
    /* the first point is no longer 0 */
    assert_int_equal(sp_sequence_point_u32(a, 0, pa), SP_OK);
    for (int d = 0; d < DIMS; d++)
        assert_true(pa[d] != 0);

    /* dimensions are scrambled independently: different seeds per dim */
    int same = 0;
    for (int d = 1; d < DIMS; d++)
        same += pa[d] == pa[0];
    assert_true(same == 0);

    sp_sequence_free(a);
    sp_sequence_free(b);
    sp_sequence_free(c);
    sp_sequence_free(plain);
}

static void test_owen_scramble_u32(void **state)
{
    (void)state;
    /* nested: values sharing their top t bits keep sharing exactly their
     * top t bits (the first differing bit stays the first differing bit) */
    uint64_t h = 99;
    for (int trial = 0; trial < 20000; trial++) {
        h = sp__hash64(h + 1);
        uint32_t seed = (uint32_t)h;
        uint32_t x = (uint32_t)(h >> 32);
        unsigned t = (unsigned)(sp__hash64(h) % 32);
        uint32_t y = x ^ (UINT32_C(0x80000000) >> t);
        y ^= (uint32_t)sp__hash64(h ^ 5) & (UINT32_C(0x7fffffff) >> t);
        uint32_t sx = sp__owen_scramble_u32(x, seed);
        uint32_t sy = sp__owen_scramble_u32(y, seed);
        uint32_t diff = sx ^ sy;
        assert_true(diff != 0);
        assert_int_equal(__builtin_clz(diff), (int)t);
    }
    /* a bijection on 16-bit prefixes (values k << 16) */
    unsigned char *seen = calloc(1u << 16, 1);
    assert_non_null(seen);
    for (uint32_t k = 0; k < (1u << 16); k++) {
        uint32_t s = sp__owen_scramble_u32(k << 16, 0xdeadbeefu) >> 16;
        assert_int_equal(seen[s], 0);
        seen[s] = 1;
    }
    free(seen);
    /* deterministic, seed-dependent */
    assert_true(sp__owen_scramble_u32(12345, 1) == sp__owen_scramble_u32(12345, 1));
    assert_true(sp__owen_scramble_u32(12345, 1) != sp__owen_scramble_u32(12345, 2));
}

static void test_random(void **state)
{
    (void)state;
    enum { DIMS = 4, N = 100000 };
    sp_sequence *a = make(SP_SEQUENCE_RANDOM, DIMS, 77);
    sp_sequence *b = make(SP_SEQUENCE_RANDOM, DIMS, 77);
    sp_sequence *c = make(SP_SEQUENCE_RANDOM, DIMS, 78);
    double sum[DIMS] = {0}, sq[DIMS] = {0};
    int differ = 0;
    for (uint64_t i = 0; i < N; i++) {
        double x[DIMS], y[DIMS], z[DIMS];
        assert_int_equal(sp_sequence_next(a, x), SP_OK);
        assert_int_equal(sp_sequence_point(b, i, y), SP_OK);
        assert_int_equal(sp_sequence_point(c, i, z), SP_OK);
        for (int d = 0; d < DIMS; d++) {
            assert_true(x[d] == y[d]);
            assert_true(x[d] >= 0.0 && x[d] < 1.0);
            differ += x[d] != z[d];
            sum[d] += x[d];
            sq[d] += x[d] * x[d];
        }
    }
    for (int d = 0; d < DIMS; d++) {
        double mean = sum[d] / N, var = sq[d] / N - mean * mean;
        /* sigma of the mean: sqrt(1/12 / N) = 0.0009 */
        assert_true(fabs(mean - 0.5) < 0.005);
        assert_true(fabs(var - 1.0 / 12.0) < 0.005);
    }
    assert_true(differ > N * DIMS * 99 / 100);
    sp_sequence_free(a);
    sp_sequence_free(b);
    sp_sequence_free(c);

    /* RANDOM allows more dimensions than Sobol */
    sp_sequence *big = make(SP_SEQUENCE_RANDOM, 100000, 1);
    double x;
    assert_int_equal(sp_sequence_coordinate(big, 5, 99999, &x), SP_OK);
    assert_true(x >= 0.0 && x < 1.0);
    sp_sequence_free(big);
}

static void test_errors(void **state)
{
    (void)state;
    sp_sequence *seq = NULL;
    uint32_t u[4];
    double x[4];
    assert_int_equal(sp_sequence_new(SP_SEQUENCE_SOBOL, 4, 0, NULL),
                     SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sequence_new(SP_SEQUENCE_SOBOL, 0, 0, &seq),
                     SP_ERROR_INVALID_ARGUMENT);
    assert_null(seq);
    assert_int_equal(sp_sequence_new(SP_SEQUENCE_RANDOM, 0, 0, &seq),
                     SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sequence_new((sp_sequence_kind)7, 4, 0, &seq),
                     SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sequence_new(SP_SEQUENCE_SOBOL, 21202, 0, &seq),
                     SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(sp_sequence_new(SP_SEQUENCE_SOBOL_OWEN, 21202, 0, &seq),
                     SP_ERROR_OUT_OF_RANGE);
    assert_null(seq);
    assert_int_equal(sp_sequence_new(SP_SEQUENCE_SOBOL, SP_SOBOL_MAX_DIMENSIONS,
                                     0, &seq), SP_OK);
    sp_sequence_free(seq);

    seq = make(SP_SEQUENCE_SOBOL, 4, 0);
    uint64_t beyond = UINT64_C(1) << 32;
    assert_int_equal(sp_sequence_point_u32(seq, beyond, u), SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(sp_sequence_point(seq, beyond, x), SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(sp_sequence_coordinate(seq, beyond, 0, x), SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(sp_sequence_coordinate(seq, 0, 4, x), SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(sp_sequence_seek(seq, beyond), SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(sp_sequence_seek(seq, UINT64_MAX), SP_ERROR_OUT_OF_RANGE);
    assert_int_equal(sp_sequence_point_u32(seq, beyond - 1, u), SP_OK);

    assert_int_equal(sp_sequence_point_u32(NULL, 0, u), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sequence_point_u32(seq, 0, NULL), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sequence_point(NULL, 0, x), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sequence_point(seq, 0, NULL), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sequence_coordinate(NULL, 0, 0, x), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sequence_coordinate(seq, 0, 0, NULL), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sequence_seek(NULL, 0), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sequence_next_u32(NULL, u), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sequence_next_u32(seq, NULL), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sequence_next(NULL, x), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sequence_next(seq, NULL), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp_sequence_dimensions(NULL), 0);
    sp_sequence_free(seq);
    sp_sequence_free(NULL);
}

static void test_all_dimensions(void **state)
{
    (void)state;
    /* every dimension of the table: the first 2^8 points are stratified and
     * the direction numbers are odd multiples (m_j odd): the point of Gray
     * code 2^j, index 2^(j+1) - 1, has its lowest set bit at 31 - j. */
    sp_sequence *seq = make(SP_SEQUENCE_SOBOL, SP_SOBOL_MAX_DIMENSIONS, 0);
    check_stratified_1d(seq, 8);
    uint32_t *p = malloc(SP_SOBOL_MAX_DIMENSIONS * sizeof *p);
    assert_non_null(p);
    for (unsigned j = 0; j < 32; j++) {
        assert_int_equal(sp_sequence_point_u32(seq, (UINT64_C(1) << (j + 1)) - 1, p),
                         SP_OK);
        for (uint32_t d = 0; d < SP_SOBOL_MAX_DIMENSIONS; d++) {
            assert_true(p[d] != 0);
            assert_int_equal(__builtin_ctz(p[d]), 31 - (int)j);
        }
    }
    free(p);
    sp_sequence_free(seq);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hash64),
        cmocka_unit_test(test_first_points),
        cmocka_unit_test(test_iteration_matches_random_access),
        cmocka_unit_test(test_end_of_sequence),
        cmocka_unit_test(test_stratification),
        cmocka_unit_test(test_owen),
        cmocka_unit_test(test_owen_scramble_u32),
        cmocka_unit_test(test_random),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_all_dimensions),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
