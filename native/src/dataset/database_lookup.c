/* database_lookup.c - the public accessors of a database and the look-ups by
 * id (synthpipe/database.h). */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <string.h>

#include "dataset/database_internal.h"

void sp_database_warnings(const sp_database *db, sp_diagnostics *diag)
{
    if (!db || !diag)
        return;
    for (size_t i = 0; i < db->material_count; i++)
        if (db->materials[i].graph)
            sp__graph_warnings(db->materials[i].graph, db->materials[i].id, diag);
}

const char *sp_database_dir(const sp_database *db)
{
    return db ? db->dir : NULL;
}

const char *sp_database_name(const sp_database *db)
{
    return db ? db->name : NULL;
}

size_t sp_database_meta_count(const sp_database *db)
{
    return db ? db->meta_count : 0;
}

const sp_meta_entry *sp_database_meta(const sp_database *db, size_t i)
{
    return db && i < db->meta_count ? &db->meta[i] : NULL;
}

size_t sp_database_material_count(const sp_database *db)
{
    return db ? db->material_count : 0;
}

const sp_material_info *sp_database_material(const sp_database *db, size_t i)
{
    return db && i < db->material_count ? &db->materials[i] : NULL;
}

size_t sp_database_model_count(const sp_database *db)
{
    return db ? db->model_count : 0;
}

const sp_model_info *sp_database_model(const sp_database *db, size_t i)
{
    return db && i < db->model_count ? &db->models[i] : NULL;
}

size_t sp_database_environment_count(const sp_database *db)
{
    return db ? db->environment_count : 0;
}

const sp_environment_info *sp_database_environment(const sp_database *db,
                                                   size_t i)
{
    return db && i < db->environment_count ? &db->environments[i] : NULL;
}

size_t sp_database_background_count(const sp_database *db)
{
    return db ? db->background_count : 0;
}

const sp_background_info *sp_database_background(const sp_database *db, size_t i)
{
    return db && i < db->background_count ? &db->backgrounds[i] : NULL;
}

size_t sp_database_class_count(const sp_database *db)
{
    return db ? db->class_count : 0;
}

const sp_class_info *sp_database_class(const sp_database *db, size_t i)
{
    return db && i < db->class_count ? &db->classes[i] : NULL;
}

/* Binary search over an array of structs whose first-named key is a string
 * at `offset`. */
static sp_status find_sorted(const void *items, size_t count, size_t size,
                             size_t offset, const char *key, size_t *index)
{
    size_t lo = 0, hi = count;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        const char *k =
            *(const char *const *)((const char *)items + mid * size + offset);
        int c = strcmp(key, k);
        if (c == 0) {
            *index = mid;
            return SP_OK;
        }
        if (c < 0)
            hi = mid;
        else
            lo = mid + 1;
    }
    return SP_ERROR_NOT_FOUND;
}

sp_status sp_database_find_material(const sp_database *db, const char *id,
                                    size_t *index)
{
    if (!db || !id || !index)
        return SP_ERROR_INVALID_ARGUMENT;
    return find_sorted(db->materials, db->material_count, sizeof *db->materials,
                       offsetof(sp_material_info, id), id, index);
}

sp_status sp_database_find_model(const sp_database *db, const char *id,
                                 size_t *index)
{
    if (!db || !id || !index)
        return SP_ERROR_INVALID_ARGUMENT;
    return find_sorted(db->models, db->model_count, sizeof *db->models,
                       offsetof(sp_model_info, id), id, index);
}

sp_status sp_database_find_environment(const sp_database *db, const char *id,
                                       size_t *index)
{
    if (!db || !id || !index)
        return SP_ERROR_INVALID_ARGUMENT;
    return find_sorted(db->environments, db->environment_count,
                       sizeof *db->environments,
                       offsetof(sp_environment_info, id), id, index);
}

sp_status sp_database_find_background(const sp_database *db, const char *id,
                                      size_t *index)
{
    if (!db || !id || !index)
        return SP_ERROR_INVALID_ARGUMENT;
    return find_sorted(db->backgrounds, db->background_count, sizeof *db->backgrounds,
                       offsetof(sp_background_info, id), id, index);
}

sp_status sp_database_find_class(const sp_database *db, const char *name,
                                 size_t *index)
{
    if (!db || !name || !index)
        return SP_ERROR_INVALID_ARGUMENT;
    return find_sorted(db->classes, db->class_count, sizeof *db->classes,
                       offsetof(sp_class_info, name), name, index);
}
