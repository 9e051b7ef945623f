/*
 * cache.h - the renderer's resource cache: models (mesh + acceleration
 * structure), textures and environment maps stay loaded across frames within
 * a byte budget, least recently used first out.
 *
 * Entries are keyed by a string ("model:meshes/chair.spm",
 * "texture:srgb:textures/oak.png", ...).  sp__cache_get() and sp__cache_put()
 * hand out a *pinned* entry: a pinned entry is never evicted, so the
 * resources of the frame being rendered stay valid; sp__cache_release()
 * unpins it.  The budget can be exceeded while everything is pinned (one
 * frame's resources always fit); eviction then catches up on release.
 * An entry's size is the bytes given to put, or to sp__cache_resize when the
 * value grew since.
 *
 * Ownership: the cache owns the values put into it and frees them with the
 * free function given to put.  Not thread-safe: the renderer uses it from
 * one thread (frame loading), never from its workers.
 */
#ifndef SP_CACHE_H
#define SP_CACHE_H

#include <stddef.h>
#include <stdint.h>

#include "synthpipe/render.h"

typedef struct sp__cache sp__cache;
typedef void (*sp__cache_free_fn)(void *value);

sp_status sp__cache_new(uint64_t budget_bytes, sp__cache **out);
void sp__cache_free(sp__cache *cache);   /* frees every value (pinned or not) */

/* The value for key, pinned, or NULL (a miss; nothing is counted then: the
 * caller loads the resource and puts it). */
void *sp__cache_get(sp__cache *cache, const char *key);
/* Insert a freshly loaded value, pinned; counts one load and bytes_read.
 * On failure the value is freed with free_fn. */
sp_status sp__cache_put(sp__cache *cache, const char *key, void *value, size_t bytes,
                        uint64_t bytes_read, sp__cache_free_fn free_fn);
/* Set the bytes counted for key's entry to `bytes`: for a value that grows
 * (or shrinks) after it was put, such as a model whose Pointiness / Random
 * Per Island arrays are computed when a material first needs them.  The
 * stats' bytes_held follow; when the budget is then exceeded, unpinned
 * entries are evicted, least recently used first (the entry itself too, if
 * it is unpinned).  SP_ERROR_INVALID_ARGUMENT when key is not in the cache
 * (nothing changes). */
sp_status sp__cache_resize(sp__cache *cache, const char *key, size_t bytes);
/* Unpin one pin of key (every get/put pins once). */
void sp__cache_release(sp__cache *cache, const char *key);
void sp__cache_stats(const sp__cache *cache, sp_cache_stats *out);

#endif
