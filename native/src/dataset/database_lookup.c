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

/* Every list of the database is read by the same three functions. */

const sp__db_array sp__db_classes = SP__DB_ARRAY(sp_class_info, classes, class, name);
const sp__db_array sp__db_meta = SP__DB_ARRAY(sp_meta_entry, meta, meta, key);

static size_t list_count(const sp_database *db, const sp__db_array *a)
{
    return db ? sp__db_count(db, a) : 0;
}

static const void *list_at(const sp_database *db, const sp__db_array *a, size_t i)
{
    if (!db || i >= sp__db_count(db, a))
        return NULL;
    return (const char *)sp__db_items(db, a) + i * a->size;
}

/* Binary search by the key (the lists are sorted by it). */
static sp_status list_find(const sp_database *db, const sp__db_array *a, const char *key,
                           size_t *index)
{
    if (!db || !key || !index)
        return SP_ERROR_INVALID_ARGUMENT;
    const char *items = sp__db_items(db, a);
    size_t lo = 0, hi = sp__db_count(db, a);
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        const char *k;
        memcpy(&k, items + mid * a->size + a->offset_key, sizeof k);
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

size_t sp_database_meta_count(const sp_database *db)
{
    return list_count(db, &sp__db_meta);
}

const sp_meta_entry *sp_database_meta(const sp_database *db, size_t i)
{
    return list_at(db, &sp__db_meta, i);
}

size_t sp_database_class_count(const sp_database *db)
{
    return list_count(db, &sp__db_classes);
}

const sp_class_info *sp_database_class(const sp_database *db, size_t i)
{
    return list_at(db, &sp__db_classes, i);
}

sp_status sp_database_find_class(const sp_database *db, const char *name, size_t *index)
{
    return list_find(db, &sp__db_classes, name, index);
}

size_t sp_database_material_count(const sp_database *db)
{
    return list_count(db, &sp__db_materials.array);
}

const sp_material_info *sp_database_material(const sp_database *db, size_t i)
{
    return list_at(db, &sp__db_materials.array, i);
}

sp_status sp_database_find_material(const sp_database *db, const char *id, size_t *index)
{
    return list_find(db, &sp__db_materials.array, id, index);
}

size_t sp_database_model_count(const sp_database *db)
{
    return list_count(db, &sp__db_models.array);
}

const sp_model_info *sp_database_model(const sp_database *db, size_t i)
{
    return list_at(db, &sp__db_models.array, i);
}

sp_status sp_database_find_model(const sp_database *db, const char *id, size_t *index)
{
    return list_find(db, &sp__db_models.array, id, index);
}

size_t sp_database_environment_count(const sp_database *db)
{
    return list_count(db, &sp__db_environments.array);
}

const sp_environment_info *sp_database_environment(const sp_database *db, size_t i)
{
    return list_at(db, &sp__db_environments.array, i);
}

sp_status sp_database_find_environment(const sp_database *db, const char *id, size_t *index)
{
    return list_find(db, &sp__db_environments.array, id, index);
}

size_t sp_database_background_count(const sp_database *db)
{
    return list_count(db, &sp__db_backgrounds.array);
}

const sp_background_info *sp_database_background(const sp_database *db, size_t i)
{
    return list_at(db, &sp__db_backgrounds.array, i);
}

sp_status sp_database_find_background(const sp_database *db, const char *id, size_t *index)
{
    return list_find(db, &sp__db_backgrounds.array, id, index);
}
