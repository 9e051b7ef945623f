/*
 * test_noise.c - the noise library (noise.h): determinism (fixed inputs give
 * fixed outputs, recorded once from this implementation and identical at
 * -O0 and -O2), seed decorrelation, documented ranges over many points,
 * Perlin's lattice zeros, the fBm statistics effects.c relies on, and the
 * exactness of the Worley search (F1 and F2 are 1-Lipschitz: a missed cell
 * would make them jump).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>

#include "render/noise.h"

/* A deterministic scatter of points over [-50, 50)^3. */
static void point(uint32_t i, float p[3])
{
    for (int k = 0; k < 3; k++)
        p[k] = sp__noise_hash3_unit((int32_t)i, k, 0, 0xabcdu) * 100.0f - 50.0f;
}

static void fixed_outputs(void **state)
{
    (void)state;
    /* Regression values of this implementation: a change here changes every
     * rendered effect (and would break "same on every machine"). */
    assert_int_equal(sp__noise_hash3(0, 0, 0, 0), 1106484830u);
    assert_int_equal(sp__noise_hash3(1, 2, 3, 4), 1354527031u);
    assert_int_equal(sp__noise_hash3(-5, 7, -9, 0xdeadbeefu), 4232905886u);
    assert_true(sp__noise_perlin(0.5f, 0.25f, 0.125f, 1) == -0.0777558088f);
    assert_true(sp__noise_perlin(-3.7f, 12.2f, 0.9f, 42) == -0.125767037f);
    assert_true(sp__noise_perlin(100.3f, -0.01f, 7.77f, 7) == 0.181324676f);
    sp__noise_fbm_params p = {5, 2.0f, 0.5f};
    assert_true(sp__noise_fbm(1.3f, 2.6f, -0.4f, 3, &p) == -0.0297944341f);
    assert_true(sp__noise_turbulence(1.3f, 2.6f, -0.4f, 3, &p) == 0.062914446f);
    float f1, f2;
    uint32_t id;
    sp__noise_worley(0.3f, 4.6f, -2.2f, 9, &f1, &f2, &id);
    assert_true(f1 == 0.604879797f);
    assert_true(f2 == 0.669649601f);
    assert_int_equal(id, 1411932184u);
    /* and the same on a second call (no hidden state) */
    for (uint32_t i = 0; i < 1000; i++) {
        float q[3];
        point(i, q);
        assert_true(sp__noise_perlin(q[0], q[1], q[2], i) == sp__noise_perlin(q[0], q[1], q[2], i));
        float a1, a2, b1, b2;
        uint32_t ia, ib;
        sp__noise_worley(q[0], q[1], q[2], i, &a1, &a2, &ia);
        sp__noise_worley(q[0], q[1], q[2], i, &b1, &b2, &ib);
        assert_true(a1 == b1 && a2 == b2 && ia == ib);
    }
}

static void hash_unit_range_and_avalanche(void **state)
{
    (void)state;
    double bits = 0;
    for (int32_t i = 0; i < 20000; i++) {
        float u = sp__noise_hash3_unit(i, -i, 3 * i, 11);
        assert_true(u >= 0.0f && u < 1.0f);
        /* flipping one input bit flips about half the output bits */
        uint32_t a = sp__noise_hash3(i, 5, 6, 7), b = sp__noise_hash3(i ^ 1, 5, 6, 7);
        bits += __builtin_popcount(a ^ b);
    }
    bits /= 20000;
    assert_true(bits > 15.0 && bits < 17.0);
}

static void perlin_range_zeros_and_statistics(void **state)
{
    (void)state;
    const int n = 400000;
    double sum = 0, sum2 = 0, maxabs = 0;
    for (int i = 0; i < n; i++) {
        float q[3];
        point((uint32_t)i, q);
        float v = sp__noise_perlin(q[0], q[1], q[2], 5);
        assert_true(v >= -1.0f && v <= 1.0f);
        sum += v;
        sum2 += (double)v * v;
        if (fabs(v) > maxabs)
            maxabs = fabs(v);
    }
    double mean = sum / n, sd = sqrt(sum2 / n - mean * mean);
    assert_true(fabs(mean) < 0.01);
    assert_true(sd > 0.2 && sd < 0.35);
    assert_true(maxabs > 0.7);   /* the range is used, not squeezed */
    /* 0 at every lattice point */
    for (int x = -3; x <= 3; x++)
        for (int y = -3; y <= 3; y++)
            assert_true(sp__noise_perlin((float)x, (float)y, 7.0f, 99) == 0.0f);
    /* continuity: small steps, small changes */
    for (int i = 0; i < 10000; i++) {
        float q[3];
        point((uint32_t)i, q);
        float a = sp__noise_perlin(q[0], q[1], q[2], 1);
        float b = sp__noise_perlin(q[0] + 1e-3f, q[1], q[2], 1);
        assert_true(fabsf(a - b) < 0.01f);
    }
    /* non-finite input: a value in range, no trap */
    float v = sp__noise_perlin(NAN, INFINITY, -INFINITY, 1);
    assert_true(v >= -1.0f && v <= 1.0f);
}

static double correlation(const float *a, const float *b, int n)
{
    double ma = 0, mb = 0;
    for (int i = 0; i < n; i++) {
        ma += a[i];
        mb += b[i];
    }
    ma /= n;
    mb /= n;
    double sab = 0, saa = 0, sbb = 0;
    for (int i = 0; i < n; i++) {
        sab += (a[i] - ma) * (b[i] - mb);
        saa += (a[i] - ma) * (a[i] - ma);
        sbb += (b[i] - mb) * (b[i] - mb);
    }
    return sab / sqrt(saa * sbb);
}

static void seeds_decorrelate(void **state)
{
    (void)state;
    enum { N = 20000 };
    static float a[N], b[N], c[N], d[N];
    sp__noise_fbm_params p = {4, 2.0f, 0.5f};
    for (int i = 0; i < N; i++) {
        float q[3];
        point((uint32_t)i, q);
        a[i] = sp__noise_perlin(q[0], q[1], q[2], 1);
        b[i] = sp__noise_perlin(q[0], q[1], q[2], 2);
        c[i] = sp__noise_fbm(q[0], q[1], q[2], 1, &p);
        d[i] = sp__noise_fbm(q[0], q[1], q[2], 2, &p);
    }
    assert_true(fabs(correlation(a, b, N)) < 0.05);
    assert_true(fabs(correlation(c, d, N)) < 0.05);
    /* the same seed: fully correlated */
    assert_true(correlation(a, a, N) > 0.999);
    /* Worley cell ids differ between seeds */
    int same = 0;
    for (int i = 0; i < 2000; i++) {
        float q[3];
        point((uint32_t)i, q);
        uint32_t i1, i2;
        sp__noise_worley(q[0], q[1], q[2], 1, NULL, NULL, &i1);
        sp__noise_worley(q[0], q[1], q[2], 2, NULL, NULL, &i2);
        same += i1 == i2;
    }
    assert_true(same < 20);
}

static void fbm_and_turbulence(void **state)
{
    (void)state;
    sp__noise_fbm_params p5 = {5, 2.0f, 0.5f};
    const int n = 200000;
    double sum = 0, sum2 = 0, tsum = 0;
    for (int i = 0; i < n; i++) {
        float q[3];
        point((uint32_t)i, q);
        float f = sp__noise_fbm(q[0], q[1], q[2], 7, &p5);
        float t = sp__noise_turbulence(q[0], q[1], q[2], 7, &p5);
        assert_true(f >= -1.0f && f <= 1.0f);
        assert_true(t >= 0.0f && t <= 1.0f);
        sum += f;
        sum2 += (double)f * f;
        tsum += t;
    }
    double mean = sum / n, sd = sqrt(sum2 / n - mean * mean);
    assert_true(fabs(mean) < 0.01);
    /* effects.c maps 5-octave fBm through a normal CDF of sd 0.155 */
    assert_true(sd > 0.145 && sd < 0.165);
    assert_true(tsum / n > 0.1 && tsum / n < 0.4);
    /* one octave is Perlin itself */
    sp__noise_fbm_params p1 = {1, 2.0f, 0.5f};
    assert_true(sp__noise_fbm(1.7f, -2.3f, 0.4f, 9, &p1) == sp__noise_perlin(1.7f, -2.3f, 0.4f, 9));
    /* bad parameters are clamped, never out of range */
    sp__noise_fbm_params bad = {100, -1.0f, 7.0f};
    float v = sp__noise_fbm(1.7f, -2.3f, 0.4f, 9, &bad);
    assert_true(v >= -1.0f && v <= 1.0f);
    assert_true(sp__noise_fbm(1.7f, -2.3f, 0.4f, 9, NULL) == sp__noise_perlin(1.7f, -2.3f, 0.4f, 9));
}

static void worley_ranges_and_exactness(void **state)
{
    (void)state;
    const float f2max = sqrtf(17.0f) / 2.0f;
    double m1 = 0;
    for (int i = 0; i < 100000; i++) {
        float q[3];
        point((uint32_t)i, q);
        float f1, f2;
        uint32_t id;
        sp__noise_worley(q[0], q[1], q[2], 3, &f1, &f2, &id);
        assert_true(f1 >= 0.0f && f1 <= f2);
        assert_true(f1 <= sqrtf(3.0f) && f2 <= f2max);
        m1 += f1;
        /* 1-Lipschitz along a random small step: an exact search never
         * jumps (a missed nearer point would) */
        float s = 0.01f;
        float f1b, f2b;
        uint32_t idb;
        sp__noise_worley(q[0] + s, q[1] - s, q[2] + s, 3, &f1b, &f2b, &idb);
        float step = s * sqrtf(3.0f) * 1.001f + 1e-5f;
        assert_true(fabsf(f1 - f1b) <= step);
        assert_true(fabsf(f2 - f2b) <= step);
        /* the id changes only where the nearest point does: F1 = F2 there */
        if (id != idb)
            assert_true(f2 - f1 <= 2 * step);
    }
    /* mean F1 of a jittered grid with one point per cell is about 0.5 */
    m1 /= 100000;
    assert_true(m1 > 0.45 && m1 < 0.6);
    /* far from the origin: same statistics (relative arithmetic) */
    float f1, f2;
    sp__noise_worley(123456.25f, -65432.5f, 9999.75f, 3, &f1, &f2, NULL);
    assert_true(f1 >= 0.0f && f1 <= f2 && f2 <= f2max);
    sp__noise_worley(NAN, 0, 0, 3, &f1, &f2, NULL);
    assert_true(f1 >= 0.0f && f1 <= f2 && f2 <= f2max);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(fixed_outputs),
        cmocka_unit_test(hash_unit_range_and_avalanche),
        cmocka_unit_test(perlin_range_zeros_and_statistics),
        cmocka_unit_test(seeds_decorrelate),
        cmocka_unit_test(fbm_and_turbulence),
        cmocka_unit_test(worley_ranges_and_exactness),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
