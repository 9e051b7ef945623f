/*
 * sampler_order.c - the render order of a sampler's samples: sorted by the
 * values of the scenario's <order by> parameters (stable, so equal keys keep
 * index order), for resource reuse.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/api_versions.h"
#include "dataset/sequence_internal.h"
#include "dataset/effect_types.h"
#include "dataset/sampler_internal.h"

typedef struct order_key {
    uint64_t index;
    double *keys;
} order_key;

/* Merge sort with an explicit key count: stable and reentrant. */
static void sort_keys(order_key *a, order_key *tmp, size_t n, size_t nkeys)
{
    if (n < 2)
        return;
    size_t h = n / 2;
    sort_keys(a, tmp, h, nkeys);
    sort_keys(a + h, tmp, n - h, nkeys);
    size_t i = 0, j = h, k = 0;
    while (i < h && j < n) {
        int c = 0;
        for (size_t q = 0; q < nkeys && !c; q++)
            c = a[i].keys[q] < a[j].keys[q] ? -1 : a[i].keys[q] > a[j].keys[q];
        if (c <= 0)
            tmp[k++] = a[i++];
        else
            tmp[k++] = a[j++];
    }
    while (i < h)
        tmp[k++] = a[i++];
    while (j < n)
        tmp[k++] = a[j++];
    memcpy(a, tmp, n * sizeof *a);
}

sp_status sp_sampler_order_range(const sp_sampler *s, uint64_t first, uint64_t n,
                                 uint64_t *order)
{
    if (!s || (!order && n) || first > s->count || n > s->count - first)
        return SP_ERROR_INVALID_ARGUMENT;
    const sp_scenario *sc = s->scenario;
    size_t nk = sc->order_count;
    if (nk == 0) {
        for (uint64_t i = 0; i < n; i++)
            order[i] = first + i;
        return SP_OK;
    }
    /* The sort is stable over the indices in increasing order, so the
     * order of a range is the full order restricted to it: only the range
     * is evaluated. */
    if (n > SIZE_MAX / sizeof(order_key) || n > SIZE_MAX / sizeof(double) / nk)
        return SP_ERROR_OUT_OF_MEMORY;
    order_key *keys = malloc((n ? n : 1) * sizeof *keys);
    order_key *tmp = malloc((n ? n : 1) * sizeof *tmp);
    double *kv = malloc((n ? n : 1) * nk * sizeof *kv);
    double *u = malloc(s->dims * sizeof *u);
    sp__value *v = malloc((sc->param_count ? sc->param_count : 1) * sizeof *v);
    sp_status st = SP_OK;
    if (!keys || !tmp || !kv || !u || !v) {
        st = SP_ERROR_OUT_OF_MEMORY;
        goto done;
    }
    for (uint64_t i = 0; i < n; i++) {
        long rp;
        if ((st = sp_sequence_point(s->sequence, sp__sampler_point_of(s, first + i, &rp), u)) != SP_OK)
            goto done;
        sp__sampler_map_values(s, u, rp, v);
        keys[i].index = first + i;
        keys[i].keys = kv + i * nk;
        for (size_t k = 0; k < nk; k++)
            keys[i].keys[k] = v[sc->order_params[k]].value;
    }
    sort_keys(keys, tmp, n, nk);
    for (uint64_t i = 0; i < n; i++)
        order[i] = keys[i].index;
done:
    free(keys);
    free(tmp);
    free(kv);
    free(u);
    free(v);
    return st;
}

sp_status sp_sampler_order(const sp_sampler *s, uint64_t *order)
{
    if (!s || !order)
        return SP_ERROR_INVALID_ARGUMENT;
    return sp_sampler_order_range(s, 0, s->count, order);
}

uint64_t sp_sampler_order_bytes(const sp_sampler *s, uint64_t n)
{
    if (!s)
        return 0;
    uint64_t per = sizeof(uint64_t); /* the caller's array */
    if (s->scenario->order_count)
        per += 2 * sizeof(order_key) + s->scenario->order_count * sizeof(double);
    return n > UINT64_MAX / per ? UINT64_MAX : n * per;
}

