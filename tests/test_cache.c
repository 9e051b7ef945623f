/* test_cache.c - the resource cache (render/cache.h): counting, pinning,
 * least-recently-used eviction, and sp__cache_resize for a value that grows
 * after it was put (a model's topology arrays). */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include "render/cache.h"

static int freed[8];

static void free_value(void *v)
{
    freed[*(int *)v]++;
    free(v);
}

static void put(sp__cache *c, const char *key, int id, size_t bytes)
{
    int *v = malloc(sizeof *v);
    assert_non_null(v);
    *v = id;
    assert_int_equal(sp__cache_put(c, key, v, bytes, 7, free_value), SP_OK);
}

static sp_cache_stats stats(const sp__cache *c)
{
    sp_cache_stats s;
    sp__cache_stats(c, &s);
    return s;
}

static void test_put_get_evict(void **state)
{
    (void)state;
    memset(freed, 0, sizeof freed);
    sp__cache *c;
    assert_int_equal(sp__cache_new(100, &c), SP_OK);
    put(c, "a", 0, 40);
    put(c, "b", 1, 40);
    assert_int_equal(stats(c).bytes_held, 80);
    assert_int_equal(stats(c).bytes_read, 14);
    sp__cache_release(c, "a");
    sp__cache_release(c, "b");
    /* a is the least recent: it goes when c does not fit */
    put(c, "c", 2, 40);
    assert_int_equal(freed[0], 1);
    assert_int_equal(stats(c).evictions, 1);
    assert_int_equal(stats(c).bytes_held, 80);
    assert_null(sp__cache_get(c, "a"));
    int *b = sp__cache_get(c, "b");
    assert_non_null(b);
    assert_int_equal(*b, 1);
    assert_int_equal(stats(c).hits, 1);
    /* everything pinned: the budget is exceeded, nothing evicted */
    put(c, "d", 3, 50);
    assert_int_equal(stats(c).bytes_held, 130);
    assert_int_equal(stats(c).evictions, 1);
    /* the release catches up: c (released, then least recent) first */
    sp__cache_release(c, "c");
    assert_int_equal(freed[2], 1);
    assert_int_equal(stats(c).bytes_held, 90);
    sp__cache_free(c);
    assert_int_equal(freed[1], 1);
    assert_int_equal(freed[3], 1);
}

static void test_resize(void **state)
{
    (void)state;
    memset(freed, 0, sizeof freed);
    sp__cache *c;
    assert_int_equal(sp__cache_new(100, &c), SP_OK);
    put(c, "old", 0, 30);
    put(c, "model", 1, 40);
    sp__cache_release(c, "old");
    /* unknown key: nothing changes */
    assert_int_equal(sp__cache_resize(c, "none", 5), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(sp__cache_resize(NULL, "model", 5), SP_ERROR_INVALID_ARGUMENT);
    assert_int_equal(stats(c).bytes_held, 70);
    /* within the budget: counted, nothing evicted */
    assert_int_equal(sp__cache_resize(c, "model", 70), SP_OK);
    assert_int_equal(stats(c).bytes_held, 100);
    assert_int_equal(stats(c).evictions, 0);
    assert_int_equal(stats(c).loads, 2);
    /* beyond it: the unpinned entry goes, the pinned one stays */
    assert_int_equal(sp__cache_resize(c, "model", 90), SP_OK);
    assert_int_equal(freed[0], 1);
    assert_int_equal(stats(c).evictions, 1);
    assert_int_equal(stats(c).bytes_held, 90);
    /* a pinned entry beyond the budget alone stays until released */
    assert_int_equal(sp__cache_resize(c, "model", 150), SP_OK);
    assert_int_equal(stats(c).bytes_held, 150);
    assert_int_equal(freed[1], 0);
    /* shrinking */
    assert_int_equal(sp__cache_resize(c, "model", 60), SP_OK);
    assert_int_equal(stats(c).bytes_held, 60);
    /* the grown size is what later eviction counts: released, then a new
     * entry that fits only without it */
    assert_int_equal(sp__cache_resize(c, "model", 80), SP_OK);
    sp__cache_release(c, "model");
    assert_int_equal(freed[1], 0);
    put(c, "next", 2, 30);
    assert_int_equal(freed[1], 1);
    assert_int_equal(stats(c).bytes_held, 30);
    assert_int_equal(stats(c).evictions, 2);
    sp__cache_free(c);
    assert_int_equal(freed[2], 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_put_get_evict),
        cmocka_unit_test(test_resize),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
