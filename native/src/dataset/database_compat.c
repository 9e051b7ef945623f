/* database_compat.c - the compatibility rule of materials and slots, and
 * the effects they accept (synthpipe/database.h). */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <string.h>

#include "dataset/database_internal.h"
#include "dataset/effect_types.h"

static int sorted_contains(const char *const *items, size_t n, const char *s)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        int c = strcmp(s, items[mid]);
        if (c == 0)
            return 1;
        if (c < 0)
            hi = mid;
        else
            lo = mid + 1;
    }
    return 0;
}

int sp_material_fits_slot(const sp_material_info *material,
                          const sp_slot_info *slot)
{
    if (!material || !slot)
        return 0;
    switch (slot->kind) {
    case SP_SLOT_TAGS:
        return (material->kinds & SP_KIND_UNIVERSAL) &&
               sp__sorted_intersect(material->tags, material->tag_count,
                                    slot->tags, slot->tag_count);
    case SP_SLOT_TARGET:
        return (material->kinds & SP_KIND_TARGETED) && slot->target &&
               sorted_contains(material->targets, material->target_count,
                               slot->target);
    case SP_SLOT_FIXED:
        return slot->material_id && material->id &&
               strcmp(slot->material_id, material->id) == 0;
    }
    return 0;
}

unsigned sp_database_effects_accepted(const sp_material_info *material,
                                      const sp_class_info *cls)
{
    if (!material)
        return 0;
    if (material->has_effects)
        return material->effects & SP_EFFECT_ALL;
    return cls ? cls->effects & SP_EFFECT_ALL : 0;
}

const char *sp_effect_name(unsigned effect_bit)
{
    for (int k = 0; k < SP__EFFECT_COUNT; k++)
        if (effect_bit == 1u << k)
            return sp__effect_type_name((sp__effect_type)k);
    return NULL;
}

sp_status sp_database_slot_candidates(const sp_database *db,
                                      const sp_slot_info *slot,
                                      unsigned pool_mask, size_t *out,
                                      size_t capacity, size_t *count)
{
    if (count)
        *count = 0;
    if (!db || !slot || !count || (!out && capacity > 0))
        return SP_ERROR_INVALID_ARGUMENT;
    if (slot->kind == SP_SLOT_FIXED) {
        if (slot->material >= db->material_count)
            return SP_ERROR_INVALID_ARGUMENT;
        if (capacity > 0)
            out[0] = slot->material;
        *count = 1;
        return SP_OK;
    }
    size_t n = 0;
    for (size_t i = 0; i < db->material_count; i++) {
        const sp_material_info *m = &db->materials[i];
        if (!(m->pools & pool_mask) || !sp_material_fits_slot(m, slot))
            continue;
        if (n < capacity)
            out[n] = i;
        n++;
    }
    *count = n;
    return SP_OK;
}
