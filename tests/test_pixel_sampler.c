/* test_pixel_sampler.c - native/src/render/pixel_sampler.h: the renderer's sample
 * numbers equal their definition (the header's formula through the public
 * sequence API), with and without the per-pixel seed cache, and keep the
 * stratification of the Sobol points. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <string.h>

#include "dataset/sequence_internal.h"
#include "render/pixel_sampler.h"

/* The definition of pixel_sampler.h, written with the public API only. */
static void reference4(uint64_t seed, uint32_t pixel, uint32_t index, uint32_t group,
                       float out[4])
{
    sp_sequence *seq;
    assert_int_equal(sp_sequence_new(SP_SEQUENCE_SOBOL, 4, 0, &seq), SP_OK);
    uint64_t key = sp__hash64(seed ^ sp__hash64(((uint64_t)pixel << 20) ^ group));
    uint32_t j = sp__owen_scramble_u32(index, (uint32_t)key);
    uint32_t p[4];
    assert_int_equal(sp_sequence_point_u32(seq, j, p), SP_OK);
    sp_sequence_free(seq);
    for (int d = 0; d < 4; d++) {
        uint32_t s = sp__owen_scramble_u32(p[d], (uint32_t)(sp__hash64(key + (uint64_t)d + 1) >> 32));
        out[d] = (float)(s >> 8) * (1.0f / 16777216.0f);
    }
}

static uint64_t next(uint64_t *s)
{
    *s = *s * UINT64_C(6364136223846793005) + UINT64_C(1442695040888963407);
    return *s >> 16;
}

static void test_matches_definition(void **state)
{
    (void)state;
    static sp__pixel_sampler ps; /* 16 KiB of tables: not on the stack */
    const uint64_t seed = 0x1234abcdULL;
    assert_int_equal(sp__pixel_sampler_init(&ps, seed), SP_OK);
    uint64_t r = 7;
    for (int t = 0; t < 3000; t++) {
        uint32_t pixel = (uint32_t)(next(&r) % 5000000u);
        /* small indices as the renderer uses them, and arbitrary ones */
        uint32_t index = t % 2 ? (uint32_t)(next(&r) % 4096u) : (uint32_t)next(&r);
        uint32_t group = (uint32_t)(next(&r) % 80u); /* some beyond the cached groups */
        float want[4], got[4], cached[4];
        reference4(seed, pixel, index, group, want);
        sp__pixel_sample4(&ps, pixel, index, group, got);
        sp__pixel_seeds c;
        sp__pixel_seeds_reset(&c, pixel);
        sp__pixel_sample4_seeded(&ps, &c, index, group, cached);
        for (int d = 0; d < 4; d++) {
            assert_true(got[d] == want[d]);
            assert_true(cached[d] == want[d]);
            assert_true(got[d] >= 0.0f && got[d] < 1.0f);
        }
    }
    sp__pixel_sampler_free(&ps);
}

/* One sp__pixel_seeds used across the samples and groups of a pixel, in any
 * order, gives the uncached values; reset moves it to another pixel. */
static void test_seed_cache_reuse(void **state)
{
    (void)state;
    static sp__pixel_sampler ps;
    assert_int_equal(sp__pixel_sampler_init(&ps, 99), SP_OK);
    sp__pixel_seeds c;
    for (uint32_t pixel = 0; pixel < 40; pixel += 13) {
        sp__pixel_seeds_reset(&c, pixel);
        for (uint32_t i = 0; i < 64; i++)
            for (uint32_t k = 0; k < 20; k++) {
                uint32_t group = (k * 7 + i) % 20;
                float a[4], b[4];
                sp__pixel_sample4(&ps, pixel, i, group, a);
                sp__pixel_sample4_seeded(&ps, &c, i, group, b);
                assert_memory_equal(a, b, sizeof a);
            }
    }
}

/* The first 2^k samples of a pixel and group are a (0, k, 2)-net in every
 * pair of the first two dimensions: one sample in each elementary interval
 * of area 2^-k (checked for the 2^a x 2^(k-a) grids, k = 6). */
static void test_stratified(void **state)
{
    (void)state;
    static sp__pixel_sampler ps;
    assert_int_equal(sp__pixel_sampler_init(&ps, 5), SP_OK);
    const int k = 6, n = 1 << k;
    for (uint32_t pixel = 0; pixel < 3; pixel++)
        for (uint32_t group = 0; group < 3; group++)
            for (int a = 0; a <= k; a++) {
                int seen[64];
                memset(seen, 0, sizeof seen);
                for (int i = 0; i < n; i++) {
                    float u[4];
                    sp__pixel_sample4(&ps, pixel, (uint32_t)i, group, u);
                    int cx = (int)(u[0] * (float)(1 << a));
                    int cy = (int)(u[1] * (float)(1 << (k - a)));
                    seen[cx * (1 << (k - a)) + cy]++;
                }
                for (int c = 0; c < n; c++)
                    assert_int_equal(seen[c], 1);
            }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_matches_definition),
        cmocka_unit_test(test_seed_cache_reuse),
        cmocka_unit_test(test_stratified),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
