/* cache.c - see cache.h.  A doubly linked list in recency order (most
 * recent first); look-ups are linear, which is fine for the tens to
 * hundreds of resources a dataset uses. */
#include <stdlib.h>
#include <string.h>

#include "render/cache.h"
#include "base/internal.h"

typedef struct entry {
    char *key;
    void *value;
    size_t bytes;
    unsigned pins;
    sp__cache_free_fn free_fn;
    struct entry *prev, *next;
} entry;

struct sp__cache {
    uint64_t budget;
    entry *head, *tail;
    sp_cache_stats stats;
};

sp_status sp__cache_new(uint64_t budget_bytes, sp__cache **out)
{
    if (!out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = calloc(1, sizeof **out);
    if (!*out)
        return SP_ERROR_OUT_OF_MEMORY;
    (*out)->budget = budget_bytes;
    return SP_OK;
}

static void unlink_entry(sp__cache *c, entry *e)
{
    if (e->prev)
        e->prev->next = e->next;
    else
        c->head = e->next;
    if (e->next)
        e->next->prev = e->prev;
    else
        c->tail = e->prev;
    e->prev = e->next = NULL;
}

static void push_front(sp__cache *c, entry *e)
{
    e->prev = NULL;
    e->next = c->head;
    if (c->head)
        c->head->prev = e;
    c->head = e;
    if (!c->tail)
        c->tail = e;
}

static void destroy(sp__cache *c, entry *e)
{
    c->stats.bytes_held -= e->bytes;
    if (e->free_fn)
        e->free_fn(e->value);
    free(e->key);
    free(e);
}

static void evict(sp__cache *c)
{
    entry *e = c->tail;
    while (e && c->stats.bytes_held > c->budget) {
        entry *prev = e->prev;
        if (e->pins == 0) {
            unlink_entry(c, e);
            destroy(c, e);
            c->stats.evictions++;
        }
        e = prev;
    }
}

void sp__cache_free(sp__cache *c)
{
    if (!c)
        return;
    entry *e = c->head;
    while (e) {
        entry *next = e->next;
        destroy(c, e);
        e = next;
    }
    free(c);
}

static entry *find(const sp__cache *c, const char *key)
{
    for (entry *e = c->head; e; e = e->next)
        if (strcmp(e->key, key) == 0)
            return e;
    return NULL;
}

void *sp__cache_get(sp__cache *c, const char *key)
{
    entry *e = c && key ? find(c, key) : NULL;
    if (!e)
        return NULL;
    e->pins++;
    c->stats.hits++;
    unlink_entry(c, e);
    push_front(c, e);
    return e->value;
}

sp_status sp__cache_put(sp__cache *c, const char *key, void *value, size_t bytes,
                        uint64_t bytes_read, sp__cache_free_fn free_fn)
{
    if (!c || !key || find(c, key)) {
        if (free_fn)
            free_fn(value);
        return SP_ERROR_INVALID_ARGUMENT;
    }
    entry *e = calloc(1, sizeof *e);
    char *k = sp__strdup(key);
    if (!e || !k) {
        free(e);
        free(k);
        if (free_fn)
            free_fn(value);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    e->key = k;
    e->value = value;
    e->bytes = bytes;
    e->pins = 1;
    e->free_fn = free_fn;
    push_front(c, e);
    c->stats.loads++;
    c->stats.bytes_read += bytes_read;
    c->stats.bytes_held += bytes;
    evict(c);
    return SP_OK;
}

sp_status sp__cache_resize(sp__cache *c, const char *key, size_t bytes)
{
    entry *e = c && key ? find(c, key) : NULL;
    if (!e)
        return SP_ERROR_INVALID_ARGUMENT;
    c->stats.bytes_held = c->stats.bytes_held - e->bytes + bytes;
    e->bytes = bytes;
    evict(c);
    return SP_OK;
}

void sp__cache_release(sp__cache *c, const char *key)
{
    entry *e = c && key ? find(c, key) : NULL;
    if (!e || e->pins == 0)
        return;
    e->pins--;
    evict(c);
}

void sp__cache_stats(const sp__cache *c, sp_cache_stats *out)
{
    if (!out)
        return;
    if (!c) {
        memset(out, 0, sizeof *out);
        return;
    }
    *out = c->stats;
}
